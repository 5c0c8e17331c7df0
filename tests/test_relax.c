/* Tests of the relaxation's stall test and resumption (section 5, docs/MODEL.md
 * §8 "stall test"): a relaxation caught in a limit cycle at the kinks of a
 * trilinear law gives up with MFT_ERR_NOT_CONVERGED and a message saying
 * why, at an iteration that does not grow with the budget; one that wanders
 * for 300 iterations (its residual far above its best for over 100 of them)
 * and then converges is not cut off; mft_relax_stable's retry, which
 * continues the first relaxation instead of repeating it, ends on the
 * iterate of one relaxation from the start with the retry's budget; an end
 * force the relaxation cannot balance ends in a cycle too, at the same
 * iteration under any budget.
 *   cc -std=c99 -O2 -I. tests/test_relax.c tests/mft_impl.c -lm && ./a.out */
#include "mft.h"
#include "tests/mft_test.h"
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
    (void)nx;
    return mft_test_report();
}
