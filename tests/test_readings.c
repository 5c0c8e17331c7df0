/* test_readings.c - the kinematic readings of the SI (docs/MODEL.md §12).
 *
 * Every reading (LITERAL, FREE_ENDS) with every handedness variant (standard,
 * mirrored in s, mirrored in z) passes the same finite-difference checks, and
 * the readings give the outcomes derived by hand:
 *  - one module, Table S1 trilinear helical law: the literal wedge is
 *    monostable (h(w) = int_0^w s f(s) ds > 0 for all w > 0), the free-ends
 *    module holds the open phase w* = 1.3667 mm uniformly -> 1 vs 2 states;
 *  - docs/MODEL.md §2c (b): literal kinematics with Table S1's law on all seven folds
 *    of the four-module MFT gives exactly the 8 states with every helical fold
 *    closed and the three circular folds in all combinations.
 */
#include "../mft.h"
#include "tests/mft_test.h"

#include <stdlib.h>

static double rnd(mft_test_rng *r) { return mft_test_uniform(r, -1.0, 1.0); }

/* max over entries of |J - FD| / (1e-6 * row scale + |FD| + |J|) */
static double jac_fd_error(const mft_model *M, const mft_load *L, double *x)
{
    int n = mft_model_nx(M, L->control), i, k;
    double *r = (double *)malloc(sizeof(double) * (size_t)n), *J = (double *)malloc(sizeof(double) * (size_t)n * (size_t)n);
    double *rp = (double *)malloc(sizeof(double) * (size_t)n), *rm = (double *)malloc(sizeof(double) * (size_t)n);
    double worst = 0.0;
    mft_residual(M, L, x, r, J);
    for (k = 0; k < n; ++k) {
        double h = 1e-6 * (1.0 + fabs(x[k])), xs = x[k];
        x[k] = xs + h; mft_residual(M, L, x, rp, NULL);
        x[k] = xs - h; mft_residual(M, L, x, rm, NULL);
        x[k] = xs;
        for (i = 0; i < n; ++i) {
            double fd = (rp[i] - rm[i]) / (2.0 * h), rs = 0.0, e;
            int kk;
            for (kk = 0; kk < n; ++kk) if (fabs(J[i * n + kk]) > rs) rs = fabs(J[i * n + kk]);
            e = fabs(fd - J[i * n + k]) / (1e-5 * rs + fabs(fd) + fabs(J[i * n + k]) + 1e-12);
            if (fabs(fd - J[i * n + k]) < 1e-7 * (rs + 1.0)) e = 0.0;
            if (e > worst) worst = e;
        }
    }
    free(r); free(J); free(rp); free(rm);
    return worst;
}

static void config_reading(mft_config *c, int kin, int hand_pattern, int N)
{
    int m;
    *c = mft_config_default();
    c->n_modules = N;
    c->kinematics = kin;
    for (m = 0; m < N; ++m) {
        int odd = m % 2;
        c->hand[m] = !odd ? MFT_HAND_STANDARD
                          : (hand_pattern == 1 ? MFT_HAND_MIRRORED
                                               : (hand_pattern == 2 ? MFT_HAND_MIRRORED_Z : MFT_HAND_STANDARD));
    }
}

/* S11 sweep in miniature: every fold-state combination, relaxed, kept if
 * stable and admissible (|phi| < pi/2), merged by label. */
static int sweep(const mft_model *M, int *found, int nfound_cap)
{
    int nx = mft_model_nx(M, MFT_CONTROL_FORCE), nb = 2 * M->N - 1, combo, count = 0, b, i;
    double *x = (double *)malloc(sizeof(double) * (size_t)nx);
    mft_newton_opts o = mft_newton_opts_default();
    mft_load z;
    memset(&z, 0, sizeof z);
    o.relax = 1;
    o.max_iter = 400;
    for (i = 0; i < nfound_cap; ++i) found[i] = 0;
    for (combo = 0; combo < (1 << nb); ++combo) {
        int bits[2 * MFT_MAX_MODULES], fb[2 * MFT_MAX_MODULES], code = 0, ok = 1;
        mft_solve_info inf;
        mft_stability_info si;
        for (b = 0; b < nb; ++b) bits[b] = (combo >> (nb - 1 - b)) & 1;
        mft_state_guess(M, bits, 1.0, x);
        if (mft_newton(M, &z, x, &o, &inf, NULL) != MFT_OK) continue;
        if (mft_stability(M, &z, x, &si, NULL, NULL) != MFT_OK || !si.stable) continue;
        for (i = 0; i < M->N; ++i)
            if (fabs(x[3 * i + 1]) > 0.5 * TC_PI || fabs(x[3 * i + 2]) > 0.5 * TC_PI) ok = 0;
        if (!ok) continue;
        mft_fold_states(M, x, fb);
        for (b = 0; b < nb; ++b) code = 2 * code + fb[b];
        if (code < nfound_cap && !found[code]) { found[code] = 1; ++count; }
    }
    free(x);
    return count;
}

int main(void)
{
    mft_test_rng seed = {12345u};
    int kin, hp, ctl, trial;

    /* 1. derivatives of every reading */
    for (kin = MFT_KIN_LITERAL; kin <= MFT_KIN_FREE_ENDS; ++kin)
        for (hp = 0; hp < 3; ++hp)
            for (ctl = 0; ctl < 2; ++ctl) {
                mft_config c;
                mft_model M;
                mft_load L;
                int n, i;
                double *x, worst = 0.0;
                config_reading(&c, kin, hp, 5);
                c.connector[0] = MFT_CON_SPC; c.connector[1] = MFT_CON_TPC;
                c.connector[2] = MFT_CON_TPC; c.connector[3] = MFT_CON_SPC;
                mft_law_table_s1_circ(&c.helic_default);
                EXPECT_EQ_INT(mft_model_init(&M, &c, NULL, 0), MFT_OK);
                memset(&L, 0, sizeof L);
                L.control = ctl; L.Fz = 0.6; L.Fs = -0.2; L.M = 0.15; L.uz = 0.3;
                n = mft_model_nx(&M, ctl);
                x = (double *)malloc(sizeof(double) * (size_t)n);
                for (trial = 0; trial < 3; ++trial) {
                    double e;
                    for (i = 0; i < n; ++i) x[i] = 0.25 * rnd(&seed);
                    for (i = 0; i < M.N; ++i) x[3 * i] *= 0.05;
                    for (i = 0; i + 1 < M.N; ++i) x[3 * M.N + i] = 0.8 + 0.7 * rnd(&seed); /* every phase */
                    e = jac_fd_error(&M, &L, x);
                    if (e > worst) worst = e;
                }
                printf("kinematics %d hand pattern %d control %d: worst Jacobian FD error %.2e\n", kin, hp, ctl, worst);
                EXPECT_TRUE(worst < 1e-4);
                free(x);
            }

    /* 2. z-mirror geometry: at q = 0 a module mirrored in z is the mirror image
     * of the standard one about z = l/2 (in its own slot of the chain) */
    {
        mft_config c;
        mft_model M;
        double q[64], X[2 * 7 * 2];
        int nd;
        config_reading(&c, MFT_KIN_LITERAL, 2, 2);
        EXPECT_EQ_INT(mft_model_init(&M, &c, NULL, 0), MFT_OK);
        memset(q, 0, sizeof q);
        mft_global_nodes(&M, q, X);
        for (nd = 0; nd < 7; ++nd) {
            EXPECT_NEAR(X[(7 + nd) * 2 + 0], M.l + (M.l - M.node0[nd][0]), 1e-12);
            EXPECT_NEAR(X[(7 + nd) * 2 + 1], M.node0[nd][1], 1e-12);
        }
        /* the end point sits on the downstream face z = 2l */
        {
            mft_end e;
            mft_end_outputs(&M, q, &e);
            EXPECT_NEAR(e.uz, 0.0, 1e-12);
            EXPECT_NEAR(e.theta, 0.0, 1e-12);
        }
    }

    /* 3. one module, Table S1 trilinear helical law: wedge vs uniform opening */
    {
        int found[2], cnt;
        mft_config c;
        mft_model M;
        config_reading(&c, MFT_KIN_LITERAL, 0, 1);
        mft_law_table_s1_circ(&c.helic_default);
        EXPECT_EQ_INT(mft_model_init(&M, &c, NULL, 0), MFT_OK);
        cnt = sweep(&M, found, 2);
        printf("one module, literal (wedge): %d stable state(s)\n", cnt);
        EXPECT_EQ_INT(cnt, 1);
        EXPECT_TRUE(found[0]);
        config_reading(&c, MFT_KIN_FREE_ENDS, 0, 1);
        mft_law_table_s1_circ(&c.helic_default);
        EXPECT_EQ_INT(mft_model_init(&M, &c, NULL, 0), MFT_OK);
        cnt = sweep(&M, found, 2);
        printf("one module, free ends (uniform opening): %d stable state(s)\n", cnt);
        EXPECT_EQ_INT(cnt, 2);
        EXPECT_TRUE(found[0] && found[1]);
        /* and the open state is the law's open phase, uniformly */
        {
            int nx = mft_model_nx(&M, MFT_CONTROL_FORCE), bits[1] = {1};
            double *x = (double *)malloc(sizeof(double) * (size_t)nx), w[2];
            mft_newton_opts o = mft_newton_opts_default();
            mft_solve_info inf;
            mft_load z;
            memset(&z, 0, sizeof z);
            o.relax = 1; o.max_iter = 400;
            mft_state_guess(&M, bits, 1.0, x);
            EXPECT_EQ_INT(mft_newton(&M, &z, x, &o, &inf, NULL), MFT_OK);
            mft_module_elongations(&M, x, 0, w);
            EXPECT_REL(w[0], 1.3 + 0.04 / 0.6, 1e-6, 1e-6);
            EXPECT_REL(w[1], 1.3 + 0.04 / 0.6, 1e-6, 1e-6);
            free(x);
        }
    }

    /* 4. docs/MODEL.md §2c (b): literal, Table S1 law on all 7 folds, N = 4 -> exactly
     * the 8 states with all helical folds closed, for several patterns */
    {
        static const char *pats[3] = {"STS", "SSS", "TTT"};
        int ip;
        for (ip = 0; ip < 3; ++ip) {
            int found[128], cnt, code, j, ok = 1;
            mft_config c;
            mft_model M;
            config_reading(&c, MFT_KIN_LITERAL, 0, 4);
            for (j = 0; j < 3; ++j) c.connector[j] = pats[ip][j] == 'S' ? MFT_CON_SPC : MFT_CON_TPC;
            mft_law_table_s1_circ(&c.helic_default);
            EXPECT_EQ_INT(mft_model_init(&M, &c, NULL, 0), MFT_OK);
            cnt = sweep(&M, found, 128);
            printf("four modules, literal, %s, Table S1 law on all folds: %d stable states\n", pats[ip], cnt);
            EXPECT_EQ_INT(cnt, 8);
            for (code = 0; code < 128; ++code) {
                int helical_open = (code & 0x55) != 0; /* bits h4 . h3 . h2 . h1 = 1010101 */
                if (found[code] && helical_open) ok = 0;
            }
            EXPECT_TRUE(ok);
        }
    }
    return mft_test_report();
}
