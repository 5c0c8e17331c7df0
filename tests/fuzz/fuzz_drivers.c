/* fuzz_drivers.c - the model set-up, the quasi-static and the dynamic
 * drivers (and the sweep's relaxation) on configurations and option structs
 * decoded from the fuzzer's bytes. Every field takes a plausible value or,
 * by the selector byte, one of a palette of hostile values (0, +-1, NaN,
 * +-inf, +-1e308, 1e-308, INT_MAX, INT_MIN, 42), so every option is tried
 * zero, negative, non-finite and huge.
 * Oracles: every return is a code of the result list; an error leaves a
 * message (msg) naming the cause; MFT_OK means every stored record is
 * finite; a run never exceeds its own bounds (it returns: a hang is what the
 * fuzzer's timeout reports). Runs are kept small after validation: a
 * configuration that resolves is clamped to at most 4 modules, 12 load steps,
 * 20 Newton iterations in a ramp and 400 time steps (the unclamped values went through
 * the checks): a ramp that fails at its floor also runs the fallback
 * relaxation of 200 x max_iter iterations, which at 100 iterations took 1 s
 * at -O2 (about 20 s, libFuzzer's timeout, under ASan + UBSan). */
#include "mft.h"
#define FUZZ_NAME "drivers"
#include "tests/fuzz/fuzz_main.h"
#include <limits.h>
#include <math.h>

typedef struct rd { const uint8_t *p; size_t n, i; } rd;
static unsigned u8(rd *r) { return r->i < r->n ? r->p[r->i++] : 0u; }
/* A value: hostile (one of the palette) when the selector byte is at least
 * `th`, else plausible in [lo, hi]. Configuration fields use a high th (a
 * run needs every field valid to get past mft_model_init), options a lower. */
static int fz_th = 200;
static double dval(rd *r, double lo, double hi)
{
    unsigned c = u8(r);
    if ((int)c < fz_th) return lo + (hi - lo) * (double)u8(r) / 255.0;
    switch (c % 9) {
    case 0: return 0.0;
    case 1: return 1.0;
    case 2: return -1.0;
    case 3: return 0.0 * HUGE_VAL; /* NaN */
    case 4: return HUGE_VAL;
    case 5: return -HUGE_VAL;
    case 6: return 1e308;
    case 7: return -1e308;
    default: return 1e-308;
    }
}
static int ival(rd *r, int lo, int hi)
{
    unsigned c = u8(r);
    if ((int)c < fz_th) return lo + (int)(u8(r) % (unsigned)(hi - lo + 1));
    switch (c % 5) {
    case 0: return 0;
    case 1: return -1;
    case 2: return INT_MAX;
    case 3: return INT_MIN;
    default: return 42;
    }
}
static void load_from(rd *r, mft_load *l)
{
    l->control = ival(r, 0, 1);
    l->Fz = dval(r, -3.0, 3.0);
    l->Fs = u8(r) % 4 ? 0.0 : dval(r, -0.5, 0.5);
    l->M = u8(r) % 4 ? 0.0 : dval(r, -0.5, 0.5);
    l->uz = dval(r, -6.0, 6.0);
}
static void newton_from(rd *r, mft_newton_opts *o)
{
    o->solver = ival(r, 0, 1);
    o->max_iter = ival(r, 5, 80);
    o->tol_res = dval(r, 1e-10, 1e-6);
    o->tol_step = dval(r, 1e-10, 1e-6);
    o->relax = ival(r, 0, 1);
    o->no_fallback = ival(r, 0, 1);
    o->lm = dval(r, 0.0, 1e-10);
}
/* outcome counts, printed at exit when MFT_FUZZ_STATS is set */
static long fz_n[8], fz_qs[32], fz_dy[32];
static void fz_stats(void)
{
    printf("drivers: %ld inputs, %ld models, qs %ld run / %ld ok, dyn %ld run / %ld ok, relax %ld run / %ld stable\n",
           fz_n[0], fz_n[1], fz_n[2], fz_n[3], fz_n[4], fz_n[5], fz_n[6], fz_n[7]);
    { int i; for (i = 0; i < 16; ++i) if (fz_qs[i] || fz_dy[i]) printf("  code -%d: qs %ld, dyn %ld\n", i, fz_qs[i], fz_dy[i]); }
}
static int finite_(double v) { return v == v && v - v == 0.0; }
static int code_ok(int st) { return st <= 0 && st > MFT_RESULT_MIN_; }

static void run_qs(const mft_model *M, rd *r)
{
    mft_qs_opts o, res;
    mft_history h;
    char msg[MFT_MSG_LEN];
    int st, i, k, hc = ival(r, 0, 1), cap = 1 + (int)(u8(r) % 14);
    memset(&o, 0, sizeof o);
    o.nsteps = ival(r, 1, 12);
    load_from(r, &o.load_start);
    load_from(r, &o.load_end);
    newton_from(r, &o.newton);
    o.stability = ival(r, 0, 1);
    st = mft_qs_opts_resolve(&o, &res, msg);
    FUZZ_ASSERT(code_ok(st));
    if (st != MFT_OK) FUZZ_ASSERT(msg[0] != 0);
    if (st == MFT_OK && res.nsteps > 12) o.nsteps = 12; /* keep the run small */
    if (st == MFT_OK && res.newton.max_iter > 20) o.newton.max_iter = 20;
    /* mostly a history that fits the options (control and records) */
    if (st == MFT_OK && u8(r) < 224) { hc = res.load_end.control; cap = (o.nsteps > 0 ? o.nsteps : 40) + 1; }
    if (mft_history_alloc(&h, M, hc == 1 ? MFT_CONTROL_DISP : (hc == 0 ? MFT_CONTROL_FORCE : hc), cap) != MFT_OK) {
        FUZZ_ASSERT(hc != 0 && hc != 1); /* only a bad control is refused */
        return;
    }
    st = mft_quasistatic(M, &o, &h, NULL);
    fz_n[2]++; fz_n[3] += st == MFT_OK; fz_qs[-st & 31]++;
    FUZZ_ASSERT(code_ok(st) && st == h.status);
    if (st != MFT_OK) FUZZ_ASSERT(h.msg[0] != 0);
    FUZZ_ASSERT(h.count <= h.cap);
    for (i = 0; i < h.count; ++i) {
        for (k = 0; k < h.nx; ++k) FUZZ_ASSERT(finite_(h.rec[i].x[k]));
        FUZZ_ASSERT(finite_(h.rec[i].e.total));
    }
    mft_history_free(&h);
}

static void run_dyn(const mft_model *M, rd *r)
{
    mft_dyn_opts o, res;
    mft_dyn_history h;
    char msg[MFT_MSG_LEN];
    double tout[3];
    int st, i, k, cap = 1 + (int)(u8(r) % 8), m;
    memset(&o, 0, sizeof o);
    o.t_end = dval(r, 1e-4, 0.01);
    o.n_out = ival(r, 1, 5);
    if (u8(r) % 8 == 0) {
        tout[0] = dval(r, 0.0, 0.002); tout[1] = dval(r, 0.002, 0.004); tout[2] = dval(r, 0.004, 0.006);
        o.t_out = tout; o.n_t_out = ival(r, 1, 3);
        if (o.n_t_out > 3) o.n_t_out = 3;
    } else o.n_t_out = u8(r) % 16 == 0 ? ival(r, 1, 3) : 0;
    o.h_max = u8(r) % 2 ? 0.0 : dval(r, 1e-5, 1e-3);
    o.max_halvings = ival(r, 1, 12);
    o.grow_after = ival(r, 1, 5);
    o.no_impact = ival(r, 0, 1);
    o.jacobian = ival(r, 0, 1);
    o.dq_max = dval(r, 0.01, 0.5);
    o.rho_inf = dval(r, 0.0, 1.0);
    o.mu = u8(r) % 2 ? 0.0 : dval(r, 1e-10, 1e-3);
    for (m = 0; m < 2; ++m) { o.c_helic[m] = u8(r) % 4 ? 0.0 : dval(r, 0.0, 1e-3); o.c_circ[m] = u8(r) % 4 ? 0.0 : dval(r, 0.0, 1e-3); }
    load_from(r, &o.load_start);
    load_from(r, &o.load_end);
    newton_from(r, &o.newton);
    o.max_steps = ival(r, 1, 400);
    st = mft_dyn_opts_resolve(&o, &res, msg);
    if (st != MFT_OK && getenv("MFT_FUZZ_MSG")) printf("dyn: %s\n", msg);
    FUZZ_ASSERT(code_ok(st));
    if (st != MFT_OK) FUZZ_ASSERT(msg[0] != 0);
    if (st == MFT_OK) {
        /* keep the run small: at most 400 step attempts and 40 iterations */
        if (res.max_steps > 400) o.max_steps = 400;
        if (res.newton.max_iter > 40) o.newton.max_iter = 40;
    }
    if (st == MFT_OK && u8(r) < 224) cap = (res.t_out ? res.n_t_out : res.n_out) + 1;
    if (mft_dyn_history_alloc(&h, M, o.load_end.control == 1 ? 1 : 0, cap) != MFT_OK) return;
    st = mft_dynamic(M, &o, &h, NULL);
    fz_n[4]++; fz_n[5] += st == MFT_OK; fz_dy[-st & 31]++;
    FUZZ_ASSERT(code_ok(st) && st == h.status);
    if (st != MFT_OK) FUZZ_ASSERT(h.msg[0] != 0);
    FUZZ_ASSERT(h.count <= h.cap);
    for (i = 0; i < h.count; ++i) {
        for (k = 0; k < h.nx; ++k) FUZZ_ASSERT(finite_(h.rec[i].x[k]));
        FUZZ_ASSERT(finite_(h.rec[i].kinetic) && finite_(h.rec[i].t));
    }
    mft_dyn_history_free(&h);
}

static void run_relax(const mft_model *M, rd *r)
{
    mft_sweep_opts o;
    mft_stability_info si;
    double x[9 * MFT_MAX_MODULES + 1];
    unsigned long long code = (unsigned long long)u8(r) | ((unsigned long long)u8(r) << 8);
    int st, stab = 0;
    if (u8(r) < 240) code &= (1ULL << (2 * M->N - 1)) - 1; /* mostly a valid combination */
    memset(&o, 0, sizeof o);
    o.tol_merge = dval(r, 1e-6, 1e-3);
    o.no_perturb = ival(r, 0, 1);
    o.perturb = dval(r, 0.0, 0.05);
    o.max_angle = dval(r, -1.0, 3.0);
    newton_from(r, &o.newton);
    if (o.newton.max_iter > 100) o.newton.max_iter = 100;
    st = mft_sweep_seed(M, code, x);
    FUZZ_ASSERT(code_ok(st));
    if (st != MFT_OK) return;
    st = mft_relax_stable(M, NULL, x, &o, &stab, &si, NULL);
    fz_n[6]++; fz_n[7] += st == MFT_OK && stab;
    FUZZ_ASSERT(code_ok(st) && (st == MFT_OK || !stab));
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    rd r;
    mft_config c;
    mft_model M;
    char msg[256];
    int st, m, what;
    if (fz_n[0]++ == 0 && getenv("MFT_FUZZ_STATS")) atexit(fz_stats);
    r.p = data; r.n = size; r.i = 0;
    what = (int)(u8(&r) % 3); /* first byte: which driver */
    fz_th = 240; /* configuration: hostile 1 field in 16 */
    memset(&c, 0, sizeof c);
    c.n_modules = ival(&r, 1, 4);
    c.R = dval(&r, 1.5, 3.0);
    c.l = dval(&r, 2.5, 4.5);
    c.beta_deg = dval(&r, 30.0, 80.0);
    c.H = u8(&r) % 2 ? 0.0 : dval(&r, 5.0, 10.0);
    c.H_factor = u8(&r) % 2 ? 0.0 : dval(&r, 0.8, 1.5);
    c.eps = u8(&r) % 2 ? 0.0 : dval(&r, 1e-5, 1e-3);
    c.end_s = dval(&r, 0.0, 1.0);
    c.contact_de = ival(&r, 0, 2);
    c.kinematics = ival(&r, 0, 2);
    for (m = 0; m < 4; ++m) { c.connector[m] = ival(&r, 0, 2); c.hand[m] = ival(&r, 0, 3); }
    if (u8(&r) % 4 == 0) {
        double k[3], b[2];
        k[0] = dval(&r, 0.5, 1.2); k[1] = dval(&r, -0.4, 0.0); k[2] = dval(&r, 0.3, 0.9);
        b[0] = dval(&r, 0.1, 0.4); b[1] = dval(&r, 0.8, 1.6);
        c.circ_default.nseg = ival(&r, 1, 3);
        if (c.circ_default.nseg >= 1 && c.circ_default.nseg <= 3) {
            memcpy(c.circ_default.k, k, sizeof k);
            memcpy(c.circ_default.brk, b, sizeof b);
        }
    }
    st = mft_model_init(&M, &c, msg, sizeof msg);
    FUZZ_ASSERT(code_ok(st));
    if (st != MFT_OK) { FUZZ_ASSERT(msg[0] != 0 && strcmp(msg, "ok") != 0); return 0; }
    fz_n[1]++;
    if (M.N > 4) return 0; /* valid, but too costly to solve here */
    fz_th = 232; /* options: hostile 1 field in 10 */
    if (what == 0) run_qs(&M, &r);
    else if (what == 1) run_dyn(&M, &r);
    else run_relax(&M, &r);
    return 0;
}
