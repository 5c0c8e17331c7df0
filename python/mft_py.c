/* python/mft_py.c - a flat C interface over mft.h for the Python module.
 *
 * Built by `make python` into build/libmft.so together with the
 * implementation of mft.h. Python sees only opaque handles, doubles, ints
 * and strings, so it never mirrors the layout of a C struct: when mft.h's
 * structs change, only this file follows. Every function that can fail
 * returns an mft.h status (MFT_OK = 0 or a negative code) and writes a
 * sentence into msg (msg_len bytes).
 */
#define MFT_IMPLEMENTATION
#include "../mft.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#if defined(_WIN32)
#define MFTPY_API __declspec(dllexport)
#else
#define MFTPY_API __attribute__((visibility("default")))
#endif

static int say(char *msg, size_t len, int code, const char *fmt, ...)
{
    va_list ap;
    if (msg && len) {
        va_start(ap, fmt);
        vsnprintf(msg, len, fmt, ap);
        va_end(ap);
    }
    return code;
}

/* the library's own sentence (it names the field or bound), else the code's text */
static const char *lib_msg(const char *m, int code) { return m && m[0] ? m : mft_result_string(code); }

MFTPY_API const char *mftpy_version(void) { return mft_version(); }
MFTPY_API const char *mftpy_result_string(int code) { return mft_result_string(code); }
MFTPY_API void mftpy_free(void *p) { free(p); }

/* ---- configuration and model ------------------------------------------ */
MFTPY_API void *mftpy_config_new(void)
{
    mft_config *c = (mft_config *)malloc(sizeof *c);
    if (c) *c = mft_config_default();
    return c;
}

/* scalar fields by name; connector / hand by index */
MFTPY_API int mftpy_config_set(void *cfg, const char *key, int index, double v, char *msg, size_t len)
{
    mft_config *c = (mft_config *)cfg;
    if (!c || !key) return say(msg, len, MFT_ERR_ARG, "no configuration or key");
    if (!strcmp(key, "n_modules")) c->n_modules = (int)v;
    else if (!strcmp(key, "R")) c->R = v;
    else if (!strcmp(key, "l")) c->l = v;
    else if (!strcmp(key, "beta_deg")) c->beta_deg = v;
    else if (!strcmp(key, "H")) c->H = v;
    else if (!strcmp(key, "H_factor")) c->H_factor = v;
    else if (!strcmp(key, "eps")) c->eps = v;
    else if (!strcmp(key, "end_s")) c->end_s = v;
    else if (!strcmp(key, "contact_de")) c->contact_de = (int)v;
    else if (!strcmp(key, "kinematics")) c->kinematics = (int)v;
    else if (!strcmp(key, "connector_form")) c->connector_form = (int)v;
    else if (!strcmp(key, "connector") || !strcmp(key, "hand")) {
        if (index < 0 || index >= MFT_MAX_MODULES)
            return say(msg, len, MFT_ERR_ARG, "%s index %d out of range 0..%d", key, index, MFT_MAX_MODULES - 1);
        if (key[0] == 'c') c->connector[index] = (int)v;
        else c->hand[index] = (int)v;
    } else return say(msg, len, MFT_ERR_ARG, "unknown configuration field '%s'", key);
    return MFT_OK;
}

/* which: "circ_default", "helic_default", "circ" (index j), "helic" (index m) */
MFTPY_API int mftpy_config_set_law(void *cfg, const char *which, int index, int nseg, const double *k, const double *brk,
                                   char *msg, size_t len)
{
    mft_config *c = (mft_config *)cfg;
    mft_law *law;
    int st;
    if (!c || !which) return say(msg, len, MFT_ERR_ARG, "no configuration or law name");
    if (!strcmp(which, "circ_default")) law = &c->circ_default;
    else if (!strcmp(which, "helic_default")) law = &c->helic_default;
    else if ((!strcmp(which, "circ") || !strcmp(which, "helic")) && index >= 0 && index < MFT_MAX_MODULES)
        law = which[0] == 'c' ? &c->circ[index] : &c->helic[index];
    else return say(msg, len, MFT_ERR_ARG, "unknown law '%s' or index %d out of range", which, index);
    st = mft_law_init(law, nseg, k, brk);
    if (st != MFT_OK) return say(msg, len, st, "%s law: %s", which, mft_result_string(st));
    return MFT_OK;
}

MFTPY_API void *mftpy_model_new(const void *cfg, int *status, char *msg, size_t len)
{
    mft_model *M = (mft_model *)malloc(sizeof *M);
    if (!M) { *status = say(msg, len, MFT_ERR_NOMEM, "out of memory"); return NULL; }
    *status = mft_model_init(M, (const mft_config *)cfg, msg, len);
    if (*status != MFT_OK) { free(M); return NULL; }
    return M;
}

/* model quantities by name; NaN for an unknown name */
MFTPY_API double mftpy_model_get(const void *model, const char *key)
{
    const mft_model *M = (const mft_model *)model;
    if (!strcmp(key, "N")) return M->N;
    if (!strcmp(key, "nq")) return M->nq;
    if (!strcmp(key, "R")) return M->R;
    if (!strcmp(key, "l")) return M->l;
    if (!strcmp(key, "beta")) return M->beta;
    if (!strcmp(key, "H")) return M->H;
    if (!strcmp(key, "H1")) return M->H1;
    if (!strcmp(key, "H2")) return M->H2;
    if (!strcmp(key, "a")) return M->a;
    if (!strcmp(key, "eps")) return M->eps;
    if (!strcmp(key, "end_s")) return M->end_s;
    return NAN;
}
MFTPY_API int mftpy_model_nx(const void *model, int control) { return mft_model_nx((const mft_model *)model, control); }
MFTPY_API int mftpy_model_connector(const void *model, int j) { return ((const mft_model *)model)->con[j]; }

/* ---- histories: one handle for both drivers --------------------------- */
typedef struct pyhist {
    int             dyn;
    int             nx;
    mft_history     qs;
    mft_dyn_history dh;
} pyhist;

static const char *QS_COLS = "t,Fz,Fs,M,uz_prescribed,uz,us,theta,reaction,E_helical,E_connector,E_total,iterations,relaxed,stable";
static const char *DYN_COLS = "t,Fz,uz,us,theta,reaction,kinetic,work,dissipated,balance,E_helical,E_connector,steps,iterations";

static void set_load(mft_load *L, int control, const double *v)
{
    memset(L, 0, sizeof *L);
    L->control = control;
    if (v) { L->Fz = v[0]; L->Fs = v[1]; L->M = v[2]; L->uz = v[3]; }
}

/* load_start / load_end: [Fz, Fs, M, uz] (may be NULL = zero). stability: 1
 * classifies every step. max_iter, tol_res <= 0: defaults. The handle is
 * returned also when the ramp fails (the converged records are kept). */
MFTPY_API void *mftpy_quasistatic(const void *model, int control, int nsteps, const double *load_start,
                                  const double *load_end, int stability, int max_iter, double tol_res, int *status,
                                  char *msg, size_t len)
{
    const mft_model *M = (const mft_model *)model;
    pyhist *h;
    mft_qs_opts o;
    if (!M || nsteps < 1 || (control != MFT_CONTROL_FORCE && control != MFT_CONTROL_DISP)) {
        *status = say(msg, len, MFT_ERR_ARG, "quasistatic: need a model, steps >= 1 and control 0 (force) or 1 (displacement)");
        return NULL;
    }
    h = (pyhist *)calloc(1, sizeof *h);
    if (!h) { *status = say(msg, len, MFT_ERR_NOMEM, "out of memory"); return NULL; }
    h->nx = mft_model_nx(M, control);
    *status = mft_history_alloc(&h->qs, M, control, nsteps + 1);
    if (*status != MFT_OK) { say(msg, len, *status, "history: %s", lib_msg(h->qs.msg, *status)); free(h); return NULL; }
    memset(&o, 0, sizeof o);
    o.nsteps = nsteps;
    set_load(&o.load_start, control, load_start);
    set_load(&o.load_end, control, load_end);
    o.newton = mft_newton_opts_default();
    if (max_iter > 0) o.newton.max_iter = max_iter;
    if (tol_res > 0) o.newton.tol_res = tol_res;
    o.stability = stability;
    *status = mft_quasistatic(M, &o, &h->qs, NULL);
    if (*status != MFT_OK)
        say(msg, len, *status, "quasistatic: %s (%d records kept)", lib_msg(h->qs.msg, *status), h->qs.count);
    return h;
}

/* force-controlled dynamic ramp from rest to load_end at t_end;
 * rho_inf < 0, mu <= 0, dq_max <= 0: defaults */
MFTPY_API void *mftpy_dynamic(const void *model, double t_end, int n_out, const double *load_end, double rho_inf,
                              double mu, double dq_max, int *status, char *msg, size_t len)
{
    const mft_model *M = (const mft_model *)model;
    pyhist *h;
    mft_dyn_opts o;
    if (!M || n_out < 1 || !(t_end > 0)) {
        *status = say(msg, len, MFT_ERR_ARG, "dynamic: need a model, t_end > 0 and n_out >= 1");
        return NULL;
    }
    h = (pyhist *)calloc(1, sizeof *h);
    if (!h) { *status = say(msg, len, MFT_ERR_NOMEM, "out of memory"); return NULL; }
    h->dyn = 1;
    h->nx = mft_model_nx(M, MFT_CONTROL_FORCE);
    *status = mft_dyn_history_alloc(&h->dh, M, MFT_CONTROL_FORCE, n_out + 1);
    if (*status != MFT_OK) { say(msg, len, *status, "history: %s", lib_msg(h->dh.msg, *status)); free(h); return NULL; }
    o = mft_dyn_opts_default();
    o.t_end = t_end;
    o.n_out = n_out;
    set_load(&o.load_end, MFT_CONTROL_FORCE, load_end);
    if (rho_inf >= 0) o.rho_inf = rho_inf;
    if (mu > 0) o.mu = mu;
    if (dq_max > 0) o.dq_max = dq_max;
    *status = mft_dynamic(M, &o, &h->dh, NULL);
    if (*status != MFT_OK)
        say(msg, len, *status, "dynamic: stopped at t = %g s: %s (%d records kept)", h->dh.failed_t,
            lib_msg(h->dh.msg, *status), h->dh.count);
    return h;
}

MFTPY_API const char *mftpy_hist_columns(const void *hist) { return ((const pyhist *)hist)->dyn ? DYN_COLS : QS_COLS; }
MFTPY_API int mftpy_hist_count(const void *hist)
{
    const pyhist *h = (const pyhist *)hist;
    return h->dyn ? h->dh.count : h->qs.count;
}
MFTPY_API int mftpy_hist_nx(const void *hist) { return ((const pyhist *)hist)->nx; }
MFTPY_API int mftpy_hist_failed_step(const void *hist)
{
    const pyhist *h = (const pyhist *)hist;
    return h->dyn ? (h->dh.status == MFT_OK ? -1 : h->dh.count) : h->qs.failed_step;
}
/* the table, row-major, count x ncols */
MFTPY_API int mftpy_hist_table(const void *hist, double *out)
{
    const pyhist *h = (const pyhist *)hist;
    int i, c = 0;
    if (h->dyn)
        for (i = 0; i < h->dh.count; ++i) {
            const mft_dyn_record *r = &h->dh.rec[i];
            double row[14];
            row[0] = r->t; row[1] = r->load.Fz; row[2] = r->end.uz; row[3] = r->end.us; row[4] = r->end.theta;
            row[5] = r->end.reaction; row[6] = r->kinetic; row[7] = r->work; row[8] = r->dissipated; row[9] = r->balance;
            row[10] = r->e.helical; row[11] = r->e.connector; row[12] = r->steps; row[13] = r->iterations;
            memcpy(out + (size_t)i * 14, row, sizeof row);
            c = 14;
        }
    else
        for (i = 0; i < h->qs.count; ++i) {
            const mft_record *r = &h->qs.rec[i];
            double row[15];
            row[0] = r->t; row[1] = r->load.Fz; row[2] = r->load.Fs; row[3] = r->load.M; row[4] = r->load.uz;
            row[5] = r->end.uz; row[6] = r->end.us; row[7] = r->end.theta; row[8] = r->end.reaction;
            row[9] = r->e.helical; row[10] = r->e.connector; row[11] = r->e.total; row[12] = r->iterations;
            row[13] = r->relaxed; row[14] = r->stable;
            memcpy(out + (size_t)i * 15, row, sizeof row);
            c = 15;
        }
    return c;
}
static const double *rec_x(const pyhist *h, int i) { return h->dyn ? h->dh.rec[i].x : h->qs.rec[i].x; }
static const double *rec_nodes(const pyhist *h, int i) { return h->dyn ? h->dh.rec[i].nodes : h->qs.rec[i].nodes; }
MFTPY_API int mftpy_hist_x(const void *hist, int i, double *x)
{
    const pyhist *h = (const pyhist *)hist;
    if (i < 0 || i >= mftpy_hist_count(hist)) return MFT_ERR_ARG;
    memcpy(x, rec_x(h, i), sizeof(double) * (size_t)h->nx);
    return MFT_OK;
}
/* global nodes of record i: N*7*2 values */
MFTPY_API int mftpy_hist_nodes(const void *hist, const void *model, int i, double *X)
{
    const pyhist *h = (const pyhist *)hist;
    if (i < 0 || i >= mftpy_hist_count(hist)) return MFT_ERR_ARG;
    memcpy(X, rec_nodes(h, i), sizeof(double) * (size_t)((const mft_model *)model)->N * MFT_NODES * 2);
    return MFT_OK;
}
MFTPY_API void mftpy_hist_free(void *hist)
{
    pyhist *h = (pyhist *)hist;
    if (!h) return;
    if (h->dyn) mft_dyn_history_free(&h->dh);
    else mft_history_free(&h->qs);
    free(h);
}

/* ---- fold states and stability ---------------------------------------- */
/* bits (2N-1) and label ((2N-1+3)/4+1 bytes) of the state x; returns the bit count */
MFTPY_API int mftpy_fold_states(const void *model, const double *x, int *bits, char *label)
{
    int nb = mft_fold_states((const mft_model *)model, x, bits);
    mft_state_label(bits, nb, label);
    return nb;
}
/* load: [Fz, Fs, M, uz]; out: stable, ndof, nactive; min_eig */
MFTPY_API int mftpy_stability(const void *model, int control, const double *load, const double *x, int *out3,
                              double *min_eig, char *msg, size_t len)
{
    mft_load L;
    mft_stability_info si;
    int st;
    set_load(&L, control, load);
    st = mft_stability((const mft_model *)model, &L, x, &si, NULL, NULL);
    if (st != MFT_OK) return say(msg, len, st, "stability: %s", mft_result_string(st));
    out3[0] = si.stable; out3[1] = si.ndof; out3[2] = si.nactive;
    *min_eig = si.min_eig;
    return MFT_OK;
}

/* ---- state sweep -------------------------------------------------------- */
typedef struct pystates {
    int            n;
    mft_sweep_info info;
    mft_state     *s;
} pystates;

MFTPY_API void *mftpy_sweep(const void *model, int cap, int *status, char *msg, size_t len)
{
    pystates *S;
    int n = 0;
    if (!model || cap < 1) { *status = say(msg, len, MFT_ERR_ARG, "sweep: need a model and cap >= 1"); return NULL; }
    S = (pystates *)calloc(1, sizeof *S);
    if (S) S->s = (mft_state *)malloc(sizeof(mft_state) * (size_t)cap);
    if (!S || !S->s) { free(S); *status = say(msg, len, MFT_ERR_NOMEM, "out of memory"); return NULL; }
    *status = mft_sweep((const mft_model *)model, NULL, S->s, cap, &n, NULL, &S->info, NULL);
    if (*status != MFT_OK) { /* the library's own sentence (it names the bound or field) */
        say(msg, len, *status, "%s", lib_msg(S->info.msg, *status));
        free(S->s); free(S);
        return NULL;
    }
    S->n = n;
    *status = MFT_OK;
    return S;
}
MFTPY_API int mftpy_states_count(const void *states) { return ((const pystates *)states)->n; }
/* combos, converged, saddles, rescued, failed, twins, inadmissible */
MFTPY_API void mftpy_states_info(const void *states, int *out7)
{
    const mft_sweep_info *i = &((const pystates *)states)->info;
    out7[0] = i->ncombos; out7[1] = i->nconverged; out7[2] = i->nsaddle; out7[3] = i->nrescued;
    out7[4] = i->nfailed; out7[5] = i->ntwins; out7[6] = i->ninadmissible;
}
/* state k: label (sizeof mft_state.label <= 2N/4+8 bytes), bits (returns nbits), num: uz, us, theta, energy,
 * min_eig, seeds, twin; x (nx values, may be NULL) */
MFTPY_API int mftpy_state_get(const void *states, int k, char *label, int *bits, double *num7, double *x)
{
    const pystates *S = (const pystates *)states;
    const mft_state *s;
    if (k < 0 || k >= S->n) return MFT_ERR_ARG;
    s = &S->s[k];
    strcpy(label, s->label);
    memcpy(bits, s->bits, sizeof(int) * (size_t)s->nbits);
    num7[0] = s->end.uz; num7[1] = s->end.us; num7[2] = s->end.theta; num7[3] = s->energy; num7[4] = s->min_eig;
    num7[5] = s->seeds; num7[6] = s->twin;
    if (x) memcpy(x, s->x, sizeof(double) * (size_t)s->nx);
    return s->nbits;
}
/* Hamming-1 edges (pairs) into edges (2*cap), *ne of them; returns the status */
MFTPY_API int mftpy_states_hamming(const void *states, int *edges, int cap, int *ne, char *msg, size_t len)
{
    const pystates *S = (const pystates *)states;
    mft_result st = mft_graph_hamming(S->s, S->n, edges, cap, ne);
    if (st != MFT_OK) say(msg, len, st, "hamming graph (cap %d edges): %s", cap, mft_result_string(st));
    return st;
}
MFTPY_API void mftpy_states_free(void *states)
{
    pystates *S = (pystates *)states;
    if (!S) return;
    free(S->s);
    free(S);
}

/* ---- calibration -------------------------------------------------------- */
MFTPY_API void *mftpy_cal_parse(const char *text, size_t n, int *status, char *msg, size_t len)
{
    mft_cal_data *d = (mft_cal_data *)calloc(1, sizeof *d);
    if (!d) { *status = say(msg, len, MFT_ERR_NOMEM, "out of memory"); return NULL; }
    *status = mft_cal_parse(d, text, n, NULL);
    if (*status != MFT_OK) {
        say(msg, len, *status, "data line %d: %s", d->err_line, d->msg);
        free(d);
        return NULL;
    }
    return d;
}
MFTPY_API void *mftpy_cal_load(const char *path, int *status, char *msg, size_t len)
{
    mft_cal_data *d = (mft_cal_data *)calloc(1, sizeof *d);
    if (!d) { *status = say(msg, len, MFT_ERR_NOMEM, "out of memory"); return NULL; }
    *status = mft_cal_load(d, path, NULL);
    if (*status != MFT_OK) {
        if (d->err_line > 0) say(msg, len, *status, "%s:%d: %s", path, d->err_line, d->msg);
        else say(msg, len, *status, "%s: %s", path, d->msg[0] ? d->msg : mft_result_string(*status));
        free(d);
        return NULL;
    }
    return d;
}
MFTPY_API int mftpy_cal_samples(const void *data) { return ((const mft_cal_data *)data)->n; }
MFTPY_API void mftpy_cal_data_free(void *data)
{
    if (!data) return;
    mft_cal_data_free((mft_cal_data *)data);
    free(data);
}

typedef struct pycal {
    mft_cal_opts opt;
    mft_cal_report  rep;
} pycal;

/* max_rounds, bootstrap, screen <= 0 and seed 0: defaults. mft_law_*: laws
 * held fixed for MFT data (nseg 0 = Table S1). */
MFTPY_API void *mftpy_cal_run(const void *data, int max_rounds, int bootstrap, int screen, unsigned seed, int circ_nseg,
                              const double *circ_k, const double *circ_brk, int *status, char *msg, size_t len)
{
    pycal *c = (pycal *)calloc(1, sizeof *c);
    if (!c) { *status = say(msg, len, MFT_ERR_NOMEM, "out of memory"); return NULL; }
    c->opt = mft_cal_opts_default();
    if (max_rounds > 0) c->opt.max_rounds = max_rounds;
    if (bootstrap > 0) c->opt.bootstrap = bootstrap;
    if (screen > 0) c->opt.screen = screen;
    if (seed) c->opt.seed = seed;
    if (circ_nseg > 0 && (*status = mft_law_init(&c->opt.mft_circ, circ_nseg, circ_k, circ_brk)) != MFT_OK) {
        say(msg, len, *status, "circular law for the MFT comparison: %s", mft_result_string(*status));
        free(c);
        return NULL;
    }
    *status = mft_cal_run((const mft_cal_data *)data, &c->opt, &c->rep);
    if (*status != MFT_OK) {
        say(msg, len, *status, "calibration: %s", c->rep.msg[0] ? c->rep.msg : mft_result_string(*status));
        free(c);
        return NULL;
    }
    return c;
}
/* report as JSON / text into buf (cap bytes); returns the length needed */
MFTPY_API size_t mftpy_cal_json(const void *cal, char *buf, size_t cap) { return mft_cal_report_json(&((const pycal *)cal)->rep, buf, cap); }
MFTPY_API size_t mftpy_cal_text(const void *cal, const void *data, char *buf, size_t cap)
{
    return mft_cal_report_text(&((const pycal *)cal)->rep, (const mft_cal_data *)data, buf, cap);
}
/* law of the S10 fit: k1 k2 k3 l1 l2 and their SDs (10 values) */
MFTPY_API int mftpy_cal_s10(const void *cal, double *out10)
{
    const mft_cal_report *r = &((const pycal *)cal)->rep;
    memcpy(out10, r->s10_p, 5 * sizeof(double));
    memcpy(out10 + 5, r->s10_sd, 5 * sizeof(double));
    return r->s10_ok;
}
/* prediction (n samples) of the baseline (which 0) or final model (1) */
MFTPY_API int mftpy_cal_predict(const void *cal, const void *data, int which, double *u, int *heldout)
{
    const pycal *c = (const pycal *)cal;
    return mft_cal_predict((const mft_cal_data *)data, &c->rep, &c->opt, which, u, heldout);
}
MFTPY_API void mftpy_cal_free(void *cal) { free(cal); }

/* CFT forward model: folds circular folds of radius R under the force history
 * F (n samples, times t or NULL), law (nseg, k, brk); writes u (n) */
MFTPY_API int mftpy_cft_simulate(int nseg, const double *k, const double *brk, int folds, double R, int n, const double *t,
                                 const double *F, double *u, char *msg, size_t len)
{
    mft_cft_model m;
    int st;
    memset(&m, 0, sizeof m);
    if ((st = mft_law_init(&m.law, nseg, k, brk)) != MFT_OK) return say(msg, len, st, "law: %s", mft_result_string(st));
    m.folds = folds;
    m.R = R;
    st = mft_cft_simulate(&m, n, t, F, u, NULL);
    if (st != MFT_OK) return say(msg, len, st, "cft_simulate: %s", mft_result_string(st));
    return MFT_OK;
}
