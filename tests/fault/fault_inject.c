/* fault_inject.c - allocation-failure injection (docs/RELIABILITY.md).
 *
 * A user program with its own MFT_MALLOC / MFT_FREE (tests/fault/fault_alloc.h,
 * built into the implementation by tests/fault/mft_impl_fault.c, as a user
 * embedding mft.h does) whose allocator counts the allocations made with
 * its context and fails the k-th. The workload is the
 * library calls of the examples: ramp.c (model, history, quasi-static ramp
 * with stability, CSV), s11_sweep.c (sweep with combination map), a dynamic
 * run (as in test_dynamic), the inertia functions, deflated Newton,
 * s11_transitions.c (a force ramp from each state), the graph search and
 * path storage, and
 * calibrate.c (parse a data file, run the calibration loop).
 *
 * One clean run counts K allocations; then for every k = 1..K the run is
 * repeated with allocation k failing. Each must stop with MFT_ERR_NOMEM
 * reported by the call that allocated, release everything (live count 0; run
 * under ASan with detect_leaks=1, a leak also fails the exit), and every
 * allocation must carry the caller's context (none with ctx NULL).
 * Prints "N passed, N failed" like the test harness. */
#include "mft.h"
#include "tests/fault/fault_alloc.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* calibrate.c's input: a CFT data file made by the CFT forward model itself
 * (2 folds, Table S1 law, 2 specimens x 2 force ramps 0 -> 4 N) */
static char cal_text[16384];
static size_t cal_len;
static void make_cal_text(void)
{
    mft_cft_model m;
    double t[40], F[40], u[40];
    int sp, tr, i, n = 40;
    size_t o;
    memset(&m, 0, sizeof m);
    mft_law_table_s1_circ(&m.law);
    m.folds = 2;
    m.R = 2.0;
    o = (size_t)snprintf(cal_text, sizeof cal_text, "# structure: cft\n# folds: 2\n# R: 2\ntrial,specimen,t,F,u\n");
    for (sp = 0; sp < 2; ++sp)
        for (tr = 0; tr < 2; ++tr) {
            m.force_scale = sp ? 1.05 : 1.0;
            for (i = 0; i < n; ++i) { t[i] = 0.1 * (i + 1); F[i] = 4.0 * i / (n - 1); }
            if (mft_cft_simulate(&m, n, t, F, u, NULL) != MFT_OK) { printf("cft_simulate failed\n"); exit(1); }
            for (i = 0; i < n; ++i)
                o += (size_t)snprintf(cal_text + o, sizeof cal_text - o, "%d,%d,%.2f,%.6f,%.6f\n", 2 * sp + tr + 1, sp + 1,
                                      t[i], F[i], u[i] + 0.002 * ((i * 7 + tr * 3 + sp) % 5 - 2));
        }
    cal_len = o;
}

#define STAGE(call)                                  \
    do {                                             \
        st = (call);                                 \
        if (st != MFT_OK) { *where = #call; goto out; } \
    } while (0)

/* The workload. Returns MFT_OK or the first failure (where = the call). */
static int workload(fi_ctx *ctx, const char **where, int with_cal)
{
    mft_config cfg = mft_config_default();
    mft_model M, M2;
    mft_history h;
    mft_dyn_history dh;
    mft_qs_opts qo = mft_qs_opts_default();
    mft_dyn_opts dyo = mft_dyn_opts_default();
    mft_state states[16];
    int combo[8], st = MFT_OK, bits[8], nst = 0;
    double Tk = 0.0;
    double Mq[11 * 11], f[11], v[11], x[64], roots[64];
    mft_solve_info inf;
    mft_sweep_info si;
    mft_cal_data d;
    mft_cal_report rep;
    mft_cal_opts co = mft_cal_opts_default();
    char msg[256];
    memset(&h, 0, sizeof h);
    memset(&dh, 0, sizeof dh);
    memset(&d, 0, sizeof d);
    memset(&rep, 0, sizeof rep);
    *where = "";
    cfg.n_modules = 3;
    cfg.alloc_ctx = ctx;
    STAGE(mft_model_init(&M, &cfg, msg, sizeof msg));
    /* ramp.c */
    STAGE(mft_history_alloc(&h, &M, MFT_CONTROL_FORCE, 9));
    qo.nsteps = 8; qo.load_end.Fz = 1.0; qo.stability = 1;
    STAGE(mft_quasistatic(&M, &qo, &h, NULL));
    STAGE(mft_fold_states(&M, h.rec[h.count - 1].x, bits) == 2 * M.N - 1 ? MFT_OK : MFT_ERR_ARG);
    /* dynamics */
    STAGE(mft_dyn_history_alloc(&dh, &M, MFT_CONTROL_FORCE, 3));
    dyo.t_end = 0.004; dyo.n_out = 2; dyo.load_end.Fz = 0.3;
    STAGE(mft_dynamic(&M, &dyo, &dh, NULL));
    memset(v, 0, sizeof v); v[1] = 0.1;
    STAGE(mft_mass_matrix(&M, dh.rec[dh.count - 1].x, 0.0, Mq, NULL, NULL));
    STAGE(mft_inertia_force(&M, dh.rec[dh.count - 1].x, v, NULL, 0.0, f, NULL));
    STAGE(mft_kinetic_energy(&M, dh.rec[dh.count - 1].x, v, 0.0, &Tk, NULL));
    /* s11_sweep.c on two modules, then deflation from the first state */
    cfg.n_modules = 2;
    STAGE(mft_model_init(&M2, &cfg, msg, sizeof msg));
    st = mft_sweep(&M2, NULL, states, 16, &nst, combo, &si, NULL);
    if (st < 0) { *where = "mft_sweep"; goto out; }
    memcpy(x, states[0].x, sizeof(double) * (size_t)states[0].nx);
    memcpy(roots, states[0].x, sizeof(double) * (size_t)M2.nq);
    x[1] += 0.05;
    st = mft_newton_deflated(&M2, NULL, x, roots, 1, M2.nq, NULL, &inf, NULL);
    if (st == MFT_ERR_NOMEM) { *where = "mft_newton_deflated"; goto out; }
    /* s11_transitions.c: force ramps from each state (short ramps) */
    {
        mft_ramp_opts ro = mft_ramp_opts_default();
        mft_transition tr[8];
        int ntr = 0;
        ro.nsteps = 6; ro.nbisect = 2; ro.ramps = 1 << MFT_RAMP_FORCE_UP;
        st = mft_transitions(&M2, states, nst, &ro, tr, 8, &ntr);
        if (st < 0) { *where = "mft_transitions"; goto out; }
    }
    /* the graph calls and path storage take the context too */
    {
        int edges[64], ne = 0, pth[16], len = 0;
        mft_path p;
        STAGE(mft_graph_hamming(states, nst, edges, 32, &ne));
        STAGE(mft_graph_shortest_path(nst, edges, ne, 0, 0, nst - 1, pth, 16, &len, ctx));
        STAGE(mft_path_alloc(&p, mft_model_nx(&M2, MFT_CONTROL_FORCE), 8, ctx));
        mft_path_free(&p);
    }
    st = MFT_OK;
    /* calibrate.c */
    if (with_cal) {
        STAGE(mft_cal_parse(&d, cal_text, cal_len, ctx));
        co.alloc_ctx = ctx; co.bootstrap = 8; co.max_rounds = 1;
        st = mft_cal_run(&d, &co, &rep);
        if (getenv("FI_DEBUG")) printf("cal_run: %d %s\n", st, rep.msg);
        if (st != MFT_OK) { *where = "mft_cal_run"; goto out; }
    }
out:
    mft_cal_data_free(&d);
    mft_history_free(&h);
    mft_dyn_history_free(&dh);
    return st;
}

/* Allocations of one call with ctx counted: with work NULL, then with a
 * caller workspace of the size its query gives. */
static long allocs_of(fi_ctx *c, long before) { return c->count - before; }

static int workspace_counts(void)
{
    fi_ctx c;
    mft_config cfg = mft_config_default();
    mft_model M;
    mft_state states[16];
    mft_sweep_info si;
    mft_solve_info inf;
    mft_dyn_history dh;
    mft_dyn_opts dyo = mft_dyn_opts_default();
    mft_history h;
    mft_qs_opts qo = mft_qs_opts_default();
    double x[64], x0[64], v[16], Mq[16 * 16], f[16], T;
    void *w;
    long b, n_null, n_work, bad = 0;
    int ns = 0;
    memset(&c, 0, sizeof c);
    cfg.n_modules = 2;
    cfg.alloc_ctx = &c;
    if (mft_model_init(&M, &cfg, NULL, 0) != MFT_OK) return 1;
#define FI_WS(name, bytes, call_null, call_work, want_zero)                                                    \
    do {                                                                                                     \
        b = c.count; (void)(call_null); n_null = allocs_of(&c, b);                                           \
        w = malloc(bytes);                                                                                   \
        b = c.count; (void)(call_work); n_work = allocs_of(&c, b);                                           \
        free(w);                                                                                             \
        printf("workspace %-22s allocations: %ld with work NULL, %ld with a caller workspace of %lu bytes\n", \
               name, n_null, n_work, (unsigned long)(bytes));                                                \
        if (!(n_work < n_null && (!(want_zero) || n_work == 0))) { ++bad; printf("  FAIL workspace %s\n", name); } \
    } while (0)
    FI_WS("mft_sweep", mft_sweep_workspace_size(&M),
          mft_sweep(&M, NULL, states, 16, &ns, NULL, &si, NULL), mft_sweep(&M, NULL, states, 16, &ns, NULL, &si, w), 1);
    memcpy(x0, states[0].x, sizeof(double) * (size_t)states[0].nx);
    memcpy(x, x0, sizeof x0); x[1] += 0.05;
    FI_WS("mft_newton_deflated", mft_newton_deflated_workspace_size(mft_model_nx(&M, MFT_CONTROL_FORCE)),
          mft_newton_deflated(&M, NULL, x, x0, 1, M.nq, NULL, &inf, NULL),
          (memcpy(x, x0, sizeof x0), x[1] += 0.05, mft_newton_deflated(&M, NULL, x, x0, 1, M.nq, NULL, &inf, w)), 1);
    memset(v, 0, sizeof v); v[1] = 0.1;
    FI_WS("mft_mass_matrix", mft_inertia_workspace_size(&M), mft_mass_matrix(&M, x0, 0.0, Mq, NULL, NULL),
          mft_mass_matrix(&M, x0, 0.0, Mq, NULL, w), 1);
    FI_WS("mft_kinetic_energy", mft_inertia_workspace_size(&M), mft_kinetic_energy(&M, x0, v, 0.0, &T, NULL),
          mft_kinetic_energy(&M, x0, v, 0.0, &T, w), 1);
    FI_WS("mft_inertia_force", mft_inertia_workspace_size(&M), mft_inertia_force(&M, x0, v, NULL, 0.0, f, NULL),
          mft_inertia_force(&M, x0, v, NULL, 0.0, f, w), 1);
    if (mft_dyn_history_alloc(&dh, &M, MFT_CONTROL_FORCE, 3) != MFT_OK) return 1;
    dyo.t_end = 0.004; dyo.n_out = 2; dyo.load_end.Fz = 0.3; /* x0 NULL: the reference relaxation too */
    FI_WS("mft_dynamic", mft_dynamic_workspace_size(&M, MFT_CONTROL_FORCE), mft_dynamic(&M, &dyo, &dh, NULL),
          mft_dynamic(&M, &dyo, &dh, w), 1);
    mft_dyn_history_free(&dh);
    if (mft_history_alloc(&h, &M, MFT_CONTROL_FORCE, 5) != MFT_OK) return 1;
    qo.nsteps = 4; qo.load_end.Fz = 0.5; qo.stability = 1; /* reference, steps and stability */
    FI_WS("mft_quasistatic", mft_quasistatic_workspace_size(&M, MFT_CONTROL_FORCE), mft_quasistatic(&M, &qo, &h, NULL),
          mft_quasistatic(&M, &qo, &h, w), 1);
    mft_history_free(&h);
#undef FI_WS
    return bad || c.live != 0;
}

int main(int argc, char **argv)
{
    fi_ctx c;
    const char *where;
    long K, k, passed = 0, failed = 0, reported = 0;
    int st, with_cal = !(argc > 1 && strcmp(argv[1], "--core") == 0);
    make_cal_text();
    fi_null_ctx = 0;
    memset(&c, 0, sizeof c);
    st = workload(&c, &where, with_cal);
    K = c.count;
    printf("clean run: %s (%s), %ld allocations with the context, %ld without, %ld live after\n",
           mft_result_string(st), where, K, fi_null_ctx, c.live);
    if (st == MFT_OK && c.live == 0 && K > 0) ++passed; else { ++failed; printf("  FAIL clean run\n"); }
    if (fi_null_ctx == 0) ++passed; else { ++failed; printf("  FAIL %ld allocations without the user context\n", fi_null_ctx); }
    for (k = 1; k <= K; ++k) {
        memset(&c, 0, sizeof c);
        c.fail_at = k;
        st = workload(&c, &where, with_cal);
        if (!c.failed) continue; /* the run took another path before reaching k */
        ++reported;
        if (st == MFT_ERR_NOMEM && c.live == 0) ++passed;
        else {
            ++failed;
            printf("  FAIL allocation %ld of %ld: %s at %s, %ld blocks still live\n", k, K, mft_result_string(st), where,
                   c.live);
        }
    }
    printf("allocation failures injected: %ld of %ld reached, %ld reported as MFT_ERR_NOMEM with nothing leaked\n",
           reported, K, reported - failed);
    if (workspace_counts() == 0) ++passed; else ++failed;
    printf("%ld passed, %ld failed\n", passed, failed);
    return failed ? 1 : 0;
}
