/* Tests of the relaxation's stall test and resumption (section 5, docs/MODEL.md
 * §8 "stall test"): a relaxation caught in a limit cycle at the kinks of a
 * trilinear law gives up with MFT_ERR_NOT_CONVERGED and a message saying
 * why, at an iteration that does not grow with the budget; one that wanders
 * for 300 iterations (its residual far above its best for over 100 of them)
 * and then converges is not cut off; mft_relax_stable's retry, which
 * continues the first relaxation instead of repeating it, ends on the
 * iterate of one relaxation from the start with the retry's budget; an end
 * force the relaxation cannot balance ends in a cycle too, at the same
 * iteration under any budget; the window stall test of a snap's
 * relaxation lets a creep that reaches tol_res within its budget run past
 * a flat window and stops one that cannot, keeping the records before it.
 *   cc -std=c99 -O2 -I. tests/test_relax.c tests/mft_impl.c -lm && ./a.out */
#include "mft.h"
#include "tests/mft_test.h"
#include "tests/test_common.h"
#include <stdlib.h>

/* the reading-table cell of the Table S1 trilinear law (docs/STUDIES.md):
 * kin 1 free ends; pattern bits SPC/TPC of the 3 interfaces (TPC = 1, the
 * first interface in the high bit); hand 0 standard, 2 mirrored in z on odd
 * modules; H = hf pi R */
static void cell(mft_model *M, int kin, int pat, int hand, int hf)
{
    double kc[3] = {0.9, -0.2, 0.6}, bc[2] = {0.2, 1.3};
    mft_config cfg = mft_config_default();
    char msg[160];
    int m;
    cfg.n_modules = 4;
    /* Eq. 15 as written, where these cases were found: under the face gaps
     * (the default) a stuck relaxation of a model with a two-ended
     * connector gap is finished by Newton (docs/MODEL.md §8) */
    cfg.connector_form = MFT_CONFORM_EQ15;
    cfg.H_factor = hf;
    cfg.kinematics = kin ? MFT_KIN_FREE_ENDS : MFT_KIN_LITERAL;
    mft_law_trilinear(&cfg.helic_default, kc, bc);
    for (m = 0; m < 3; ++m) cfg.connector[m] = (pat >> (2 - m)) & 1 ? MFT_CON_TPC : MFT_CON_SPC;
    for (m = 0; m < 4; ++m) cfg.hand[m] = hand && (m % 2) ? MFT_HAND_MIRRORED_Z : MFT_HAND_STANDARD;
    if (mft_model_init(M, &cfg, msg, sizeof msg) != MFT_OK) { printf("model: %s\n", msg); exit(2); }
}

/* relax the sweep seed `code` with the sweep's relaxation settings and
 * budget max_iter; the status, x and info */
static int relax(const mft_model *M, int code, int max_iter, double *x, mft_solve_info *inf)
{
    mft_newton_opts o = mft_sweep_opts_default().newton;
    o.max_iter = max_iter;
    mft_sweep_seed(M, (unsigned long long)code, x);
    return mft_newton(M, NULL, x, &o, inf, NULL);
}

/* "seen by iteration N" of the stall message, or -1 */
static int seen_at(const char *msg)
{
    const char *p = strstr(msg, "seen by iteration ");
    return p ? atoi(p + 18) : -1;
}

/* A ramp of the creeping tube (the case of tests/fuzz/fuzz_drivers.c,
 * rounded, as in tests/test_quasistatic.c): literal kinematics, SPC,
 * default, SPC connectors (face gaps), D/E contact on, eps = 2.1e-4;
 * Gauss-Newton with max_iter 100 (snap relaxations of 20000 iterations,
 * stall window 2000), from Fz = f0 to Fz = f1, M = m1 in 12 steps. */
static int creep_ramp(mft_model *M, double f0, double f1, double m1, double tol_res, mft_history *h)
{
    mft_qs_opts o;
    tc_creeping_tube(M);
    memset(&o, 0, sizeof o);
    o.nsteps = 12;
    o.load_start.Fz = f0;
    o.load_end.Fz = f1; o.load_end.M = m1;
    o.newton.solver = MFT_SOLVER_GN_CHOLESKY; o.newton.max_iter = 100; o.newton.relax = 1;
    o.newton.tol_res = tol_res; o.newton.tol_step = 3.3e-7; o.newton.lm = 2.3e-11;
    mft_history_alloc(h, M, MFT_CONTROL_FORCE, o.nsteps + 1);
    return mft_quasistatic(M, &o, h, NULL);
}

int main(void)
{
    mft_model M;
    double x[MFT_STATE_MAX_X + 1], y[MFT_STATE_MAX_X + 1];
    mft_solve_info inf;
    int st, at400, at1e5, nx, i, stab = -1;
    double d;

    /* 1. a limit cycle: free ends, S T T, standard hands, H = 2 pi R, seed
     * 12 of the sweep: the kink cool-down (tau to its floor after 15
     * iterations without a 10 % better residual) repeats with period 30 and
     * the state with it */
    cell(&M, 1, 3, 0, 2);
    nx = mft_model_nx(&M, MFT_CONTROL_FORCE);
    st = relax(&M, 12, 400, x, &inf);
    EXPECT_EQ_INT(st, MFT_ERR_NOT_CONVERGED);
    EXPECT_MSG(strstr(inf.msg, "limit cycle (period 30,") != NULL, "stall message: %s", inf.msg);
    EXPECT_MSG(strstr(inf.msg, "more iterations cannot help") != NULL, "stall message: %s", inf.msg);
    at400 = seen_at(inf.msg);
    EXPECT_MSG(at400 > 0 && at400 < 400, "cycle seen by iteration %d (budget 400)", at400);
    EXPECT_MSG(inf.res_norm > 1.0, "residual in the cycle %g (far from converged)", inf.res_norm);
    /* the same run with 250 x the budget gives up at the same iteration */
    st = relax(&M, 12, 100000, y, &inf);
    at1e5 = seen_at(inf.msg);
    EXPECT_EQ_INT(st, MFT_ERR_NOT_CONVERGED);
    EXPECT_EQ_INT(at1e5, at400);
    /* mft_relax_stable reports it failed (the sweep counts it in nfailed) */
    mft_sweep_seed(&M, 12ULL, x);
    EXPECT_EQ_INT(mft_relax_stable(&M, NULL, x, NULL, &stab, NULL, NULL), MFT_ERR_NOT_CONVERGED);
    EXPECT_EQ_INT(stab, 0);
    /* ... and ends on the iterate of one relaxation from the start with the
     * retry's budget (4 x 400): the retry resumes the first relaxation, and
     * the cycle's whole periods are skipped in both */
    st = relax(&M, 12, 1600, y, &inf);
    EXPECT_EQ_INT(st, MFT_ERR_NOT_CONVERGED);
    for (d = 0.0, i = 0; i < M.nq; ++i) if (fabs(x[i] - y[i]) > d) d = fabs(x[i] - y[i]);
    EXPECT_MSG(d <= 1e-9, "relax_stable's failed iterate vs one 1600-iteration relaxation: max |dq| = %.3g", d);

    /* 2. a slow relaxation is not cut off: free ends, T T T, mirrored in z,
     * H = 2 pi R, seed 114 wanders (residual 4 .. 6e5, tau 0.5 .. 512) and
     * converges after 300 iterations into a stable state */
    cell(&M, 1, 7, 2, 2);
    st = relax(&M, 114, 250, x, &inf);
    EXPECT_EQ_INT(st, MFT_ERR_NOT_CONVERGED);
    EXPECT_MSG(strstr(inf.msg, "limit cycle") == NULL, "a wandering run reported as a cycle: %s", inf.msg);
    st = relax(&M, 114, 400, x, &inf);
    EXPECT_EQ_INT(st, MFT_OK);
    EXPECT_MSG(inf.iterations > 300 && inf.iterations < 400, "converged in %d iterations", inf.iterations);
    EXPECT_TRUE(inf.res_norm < 1e-7);
    mft_sweep_seed(&M, 114ULL, y);
    EXPECT_EQ_INT(mft_relax_stable(&M, NULL, y, NULL, &stab, NULL, NULL), MFT_OK);
    EXPECT_EQ_INT(stab, 1);
    /* 3. under load: the S11 model (chosen helical law, not from the SI)
     * pressed by a 10 N end force from the all-closed seed, which the
     * relaxation does not balance (residual ~100 N): it gives up, whatever
     * the budget, where the kink cool-down starts to repeat */
    {
        double kh[3] = {1.3, -1.0, 1.3}, bh[2] = {0.2, 1.3};
        mft_config cfg = mft_config_default();
        mft_newton_opts o = mft_sweep_opts_default().newton;
        mft_load ld;
        int b, at[2] = {0, 0}, budget[2] = {400, 40000};
        cfg.n_modules = 4;
        cfg.connector_form = MFT_CONFORM_EQ15; /* as in cell() */
        mft_law_trilinear(&cfg.helic_default, kh, bh);
        EXPECT_EQ_INT(mft_model_init(&M, &cfg, NULL, 0), MFT_OK);
        memset(&ld, 0, sizeof ld);
        ld.Fz = -10.0;
        for (b = 0; b < 2; ++b) {
            mft_sweep_seed(&M, 0ULL, x);
            o.max_iter = budget[b];
            st = mft_newton(&M, &ld, x, &o, &inf, NULL);
            EXPECT_EQ_INT(st, MFT_ERR_NOT_CONVERGED);
            at[b] = seen_at(inf.msg);
            EXPECT_MSG(inf.res_norm > 1.0, "residual %g", inf.res_norm);
        }
        EXPECT_MSG(at[0] > 0 && at[0] == at[1], "cycle seen by iteration %d (budget 400) and %d (budget 40000): %s", at[0],
                   at[1], inf.msg);
    }
    /* 4. the window stall test of a snap's relaxation (docs/MODEL.md §16)
     * in a four-module face-gap tube whose relaxations creep (residual
     * 1e-6 .. 1e-5 N falling about 1 % per 1000 iterations): a slow one
     * that converges is not cut, a hopeless one stops early */
    {
        mft_history h;
        const char *p;
        int at = -1, need = -1, left = -1;
        /* a creep that arrives: the carry to 0.58 N at tol_res 3e-6 flows
         * for ~9900 iterations, residual within 0.5 .. 10 x its best for
         * more than a window (2000): the energy still falls and the
         * residual's rate reaches tol_res within the budget */
        EXPECT_EQ_INT(creep_ramp(&M, 0.58, 0.74, -0.44, 3e-6, &h), MFT_OK);
        EXPECT_EQ_INT(h.count, 13);
        printf("   carry at tol_res 3e-6: %d iterations (window 2000, budget 20000)\n", h.rec[0].iterations);
        EXPECT_MSG(h.rec[0].relaxed && h.rec[0].iterations > 4 * 2000, "record 0: %d iterations", h.rec[0].iterations);
        EXPECT_TRUE(h.rec[12].iterations < 20);
        mft_history_free(&h);
        /* hopeless: from 0.1 to 0.6 N at tol_res 7.8e-7 the third step's
         * snap relaxation creeps too slowly to reach tol_res in its 20000:
         * it stops at its first look (one window), the three converged
         * records kept */
        EXPECT_EQ_INT(creep_ramp(&M, 0.1, 0.6, 0.0, 7.8e-7, &h), MFT_ERR_NOT_CONVERGED);
        printf("   hopeless: %s\n", h.msg);
        EXPECT_EQ_INT(h.status, MFT_ERR_NOT_CONVERGED);
        EXPECT_EQ_INT(h.failed_step, 3);
        EXPECT_EQ_INT(h.count, 3);
        p = strstr(h.msg, "relaxation stalled at iteration ");
        EXPECT_TRUE(p != NULL);
        if (p) EXPECT_EQ_INT(sscanf(p, "relaxation stalled at iteration %d: creeping, %d more needed, %d left", &at, &need, &left), 3);
        EXPECT_MSG(at >= 2000 && at < 20000 / 4, "stalled at %d of 20000 (window 2000)", at);
        EXPECT_MSG(need > left && left == 20000 - at, "needs %d, %d left", need, left);
        mft_history_free(&h);
    }
    (void)nx;
    return mft_test_report();
}
