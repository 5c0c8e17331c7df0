/* test_stability.c - the constrained reduced-Hessian criterion (section 12)
 * against a finite perturbation test (perturb, relax with opts.relax). */
#include "mft.h"
#include "tests/mft_test.h"
#include "tests/test_common.h"

/* perturb q by amp along a random direction, relax, return max |q - q*| */
static double perturb_relax(const mft_model *M, const mft_load *L, const double *xs, mft_test_rng *rng, double amp)
{
    double x[200], d = 0.0;
    int n = mft_model_nx(M, L->control), i;
    mft_newton_opts o = mft_newton_opts_default();
    mft_solve_info inf;
    memcpy(x, xs, sizeof(double) * (size_t)n);
    for (i = 0; i < M->nq; ++i) x[i] += amp * mft_test_uniform(rng, -1, 1);
    o.relax = 1;
    if (mft_newton(M, L, x, &o, &inf, NULL) != MFT_OK) return -1.0;
    for (i = 0; i < M->nq; ++i) d = fmax(d, fabs(x[i] - xs[i]));
    return d;
}

int main(void)
{
    mft_model M;
    mft_load L;
    mft_stability_info si;
    double x[200], xf[200];
    int n, nd, rep, i;
    mft_test_rng rng = {55};
    printf("test_stability (mft %s)\n", mft_version());
    TEST_SECTION("reference state: stable");
    tc_model(&M, 6, NULL, NULL, 0);
    memset(&L, 0, sizeof L);
    EXPECT_EQ_INT(mft_reference(&M, MFT_CONTROL_FORCE, x, NULL), MFT_OK);
    EXPECT_EQ_INT(mft_stability(&M, &L, x, &si, NULL, NULL), MFT_OK);
    printf("   reference: stable %d, ndof %d, min eig %.3e\n", si.stable, si.ndof, si.min_eig);
    EXPECT_EQ_INT(si.stable, 1);
    for (rep = 0; rep < 3; ++rep) {
        double d = perturb_relax(&M, &L, x, &rng, 1e-3);
        EXPECT_TRUE(d >= 0.0 && d < 1e-6); /* returns */
    }
    TEST_SECTION("a connector held by displacement control on its spinodal");
    tc_model(&M, 2, "S", NULL, 0);
    n = mft_model_nx(&M, MFT_CONTROL_FORCE);
    nd = mft_model_nx(&M, MFT_CONTROL_DISP);
    memset(&L, 0, sizeof L);
    L.control = MFT_CONTROL_DISP;
    L.uz = 0.7; /* the connector's w ~ 0.7 mm lies on the middle (negative) slope */
    mft_reference(&M, MFT_CONTROL_DISP, x, NULL);
    x[3 * M.N] = 0.7;
    EXPECT_EQ_INT(mft_newton(&M, &L, x, NULL, NULL, NULL), MFT_OK);
    {
        double w[4];
        mft_connector_elongations(&M, x, 0, w);
        printf("   uz = %.2f: connector w = %.4f..%.4f, reaction %.4f N\n", L.uz, w[0], w[1], -x[nd - 1]);
        EXPECT_EQ_INT(mft_law_phase(&M.circ[0], w[0]), 1);
    }
    EXPECT_EQ_INT(mft_stability(&M, &L, x, &si, NULL, NULL), MFT_OK);
    printf("   under displacement control: stable %d (min eig %.3e)\n", si.stable, si.min_eig);
    EXPECT_EQ_INT(si.stable, 1);
    /* the same state under the reaction as a dead load: unstable */
    {
        mft_load F;
        double dir[200], r[200], mx = 0.0;
        memset(&F, 0, sizeof F);
        F.Fz = -x[nd - 1];
        memcpy(xf, x, sizeof(double) * (size_t)n);
        mft_residual(&M, &F, xf, r, NULL);
        for (i = 0; i < n; ++i) mx = fmax(mx, fabs(r[i]));
        EXPECT_TRUE(mx < 1e-8); /* it is an equilibrium under force control too */
        EXPECT_EQ_INT(mft_stability(&M, &F, xf, &si, dir, NULL), MFT_OK);
        printf("   under the dead load F = %.4f N: stable %d (min eig %.3e)\n", F.Fz, si.stable, si.min_eig);
        EXPECT_EQ_INT(si.stable, 0);
        /* a random perturbation may fall back into Newton's basin of the
         * saddle; along the reduced eigenvector (a feasible direction) of
         * either sign the state must leave */
        for (rep = 0; rep < 2; ++rep) {
            double xp[200], nrm = 0.0, d = 0.0;
            mft_newton_opts o = mft_newton_opts_default();
            memcpy(xp, xf, sizeof(double) * (size_t)n);
            for (i = 0; i < M.nq; ++i) nrm = fmax(nrm, fabs(dir[i]));
            for (i = 0; i < M.nq; ++i) xp[i] += (rep ? -1e-3 : 1e-3) * dir[i] / nrm;
            o.relax = 1;
            EXPECT_EQ_INT(mft_newton(&M, &F, xp, &o, NULL, NULL), MFT_OK);
            for (i = 0; i < M.nq; ++i) d = fmax(d, fabs(xp[i] - xf[i]));
            printf("   perturbed by %+.0e along the unstable direction and relaxed: moved %.3e\n", rep ? -1e-3 : 1e-3, d);
            EXPECT_TRUE(d > 1e-2); /* leaves */
        }
        {
            int left = 0;
            for (rep = 0; rep < 3; ++rep) left += perturb_relax(&M, &F, xf, &rng, 1e-3) > 1e-2;
            printf("   random perturbations that left the saddle: %d of 3\n", left);
        }
        L.control = MFT_CONTROL_DISP;
        for (rep = 0; rep < 3; ++rep) {
            double d = perturb_relax(&M, &L, x, &rng, 1e-3);
            EXPECT_TRUE(d >= 0.0 && d < 1e-6); /* under displacement control it returns */
        }
    }
    return mft_test_report();
}
