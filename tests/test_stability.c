/* test_stability.c - the constrained reduced-Hessian criterion (section 12)
 * against a finite perturbation test (perturb, relax with opts.relax), and
 * its symmetric eigen-solver (mft_sym_eig) on matrices of known spectrum. */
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

/* A = Q diag(lam) Q^T, Q a product of n random Householder reflectors: the
 * eigenvalues are lam (sorted), whatever the multiplicities. Returns the
 * worst of |eig - lam| / max|lam|, the eigen-residual and ||V^T V - I||. */
static double eig_known(int n, const double *lam, mft_test_rng *rng)
{
    static double A[40 * 40], A0[40 * 40], V[40 * 40], Q[40 * 40], ev[40], ls[40];
    double u[40], worst = 0.0, sc = 0.0;
    int i, j, k, r;
    for (i = 0; i < n * n; ++i) Q[i] = 0.0;
    for (i = 0; i < n; ++i) Q[i * n + i] = 1.0;
    for (r = 0; r < n; ++r) {
        double uu = 0.0;
        for (i = 0; i < n; ++i) { u[i] = mft_test_uniform(rng, -1, 1); uu += u[i] * u[i]; }
        for (j = 0; j < n; ++j) {
            double s = 0.0;
            for (i = 0; i < n; ++i) s += u[i] * Q[i * n + j];
            for (i = 0; i < n; ++i) Q[i * n + j] -= 2.0 * s / uu * u[i];
        }
    }
    for (i = 0; i < n; ++i)
        for (j = 0; j < n; ++j) {
            double s = 0.0;
            for (k = 0; k < n; ++k) s += Q[i * n + k] * lam[k] * Q[j * n + k];
            A[i * n + j] = A0[i * n + j] = s;
        }
    EXPECT_EQ_INT(mft_sym_eig(n, A, ev, V), MFT_OK);
    for (i = 0; i < n; ++i) { ls[i] = lam[i]; sc = fmax(sc, fabs(lam[i])); }
    for (i = 0; i < n; ++i) /* insertion sort of the expected spectrum */
        for (j = i; j > 0 && ls[j] < ls[j - 1]; --j) { double t = ls[j]; ls[j] = ls[j - 1]; ls[j - 1] = t; }
    if (!(sc > 0.0)) sc = 1.0;
    for (i = 0; i < n; ++i) worst = fmax(worst, fabs(ev[i] - ls[i]) / sc);
    for (j = 0; j < n; ++j)
        for (i = 0; i < n; ++i) {
            double s = -ev[j] * V[i * n + j], o = i == j ? -1.0 : 0.0;
            for (k = 0; k < n; ++k) { s += A0[i * n + k] * V[k * n + j]; o += V[k * n + i] * V[k * n + j]; }
            worst = fmax(worst, fmax(fabs(s) / sc, fabs(o)));
        }
    return worst;
}

static void test_sym_eig(mft_test_rng *rng)
{
    double lam[40], worst = 0.0, e[40], T[40 * 40];
    int n, i, kind;
    TEST_SECTION("mft_sym_eig: known spectra (random, repeated zeros, clusters, one value)");
    for (n = 1; n <= 40; ++n)
        for (kind = 0; kind < 4; ++kind) {
            for (i = 0; i < n; ++i) {
                if (kind == 0) lam[i] = mft_test_uniform(rng, -5, 5);
                else if (kind == 1) lam[i] = i < n / 2 ? 0.0 : mft_test_uniform(rng, 0.5, 2); /* a null space */
                else if (kind == 2) lam[i] = (i % 3) + 1e-9 * mft_test_uniform(rng, -1, 1);
                else lam[i] = -3.0;
            }
            worst = fmax(worst, eig_known(n, lam, rng));
        }
    printf("   n = 1..40, 160 matrices: worst eigenvalue error / residual / orthogonality %.2e\n", worst);
    EXPECT_TRUE(worst < 1e-12);
    TEST_SECTION("mft_sym_eig: the second-difference matrix, 2 - 2 cos(k pi / (n + 1))");
    n = 37;
    for (i = 0; i < n * n; ++i) T[i] = 0.0;
    for (i = 0; i < n; ++i) { T[i * n + i] = 2.0; if (i + 1 < n) T[i * n + i + 1] = T[(i + 1) * n + i] = -1.0; }
    EXPECT_EQ_INT(mft_sym_eig(n, T, e, NULL), MFT_OK);
    worst = 0.0;
    for (i = 0; i < n; ++i) worst = fmax(worst, fabs(e[i] - (2.0 - 2.0 * cos((i + 1) * 3.14159265358979323846 / (n + 1)))));
    printf("   n = %d: worst |eig - closed form| %.2e\n", n, worst);
    EXPECT_TRUE(worst < 1e-13);
}

/* The Table S1 MFT (linear helical law, as in S9) held at uz: the reduced
 * eigenvector dir is tangent to the constraints (g_C, g_F and the end
 * constraint rows annihilate it) and its Rayleigh quotient in the scaled
 * coordinates is min_eig (checks the null space and the eigen-solve). */
static void test_null_space(void)
{
    static double J[200 * 200], r[200];
    double x[200], dir[200], wtan = 0.0, wray = 0.0;
    mft_config cfg = mft_config_default();
    mft_model M;
    mft_load L;
    mft_stability_info si;
    char msg[200];
    int nx, k, i, j, nst = 0, nun = 0;
    TEST_SECTION("null space and reduced eigenvector on the Table S1 MFT under displacement control");
    mft_law_linear(&cfg.helic_default, 0.9);
    EXPECT_EQ_INT(mft_model_init(&M, &cfg, msg, sizeof msg), MFT_OK);
    nx = mft_model_nx(&M, MFT_CONTROL_DISP);
    memset(&L, 0, sizeof L);
    L.control = MFT_CONTROL_DISP;
    mft_reference(&M, MFT_CONTROL_DISP, x, NULL);
    for (k = 1; k <= 16; ++k) {
        double dmax = 0.0, num = 0.0, den = 0.0;
        L.uz = 0.5 * k;
        x[3 * M.N] = L.uz;
        if (mft_newton(&M, &L, x, NULL, NULL, NULL) != MFT_OK) continue;
        EXPECT_EQ_INT(mft_stability(&M, &L, x, &si, dir, NULL), MFT_OK);
        if (si.ndof == 0) continue;
        nst += si.stable; nun += !si.stable;
        mft_residual(&M, &L, x, r, J);
        for (i = 0; i < M.nq; ++i) dmax = fmax(dmax, fabs(J[i * nx + i]));
        for (j = M.nq; j < nx; ++j) {
            double g = 0.0, gn = 0.0, dn = 0.0;
            if (j >= M.nq + M.nmu && j < M.nq + M.nmu + M.nlam) continue; /* contacts: active or not */
            for (i = 0; i < M.nq; ++i) { g += J[i * nx + j] * dir[i]; gn += J[i * nx + j] * J[i * nx + j]; dn += dir[i] * dir[i]; }
            wtan = fmax(wtan, fabs(g) / sqrt(gn * dn));
        }
        for (i = 0; i < M.nq; ++i) {
            double d = fabs(J[i * nx + i]), sc = 1.0 / sqrt(d > 1e-6 * dmax ? d : 1e-6 * dmax);
            den += dir[i] / sc * dir[i] / sc;
            for (j = 0; j < M.nq; ++j) num += dir[i] * 0.5 * (J[i * nx + j] + J[j * nx + i]) * dir[j];
        }
        wray = fmax(wray, fabs(num / den - si.min_eig) / fmax(fabs(si.min_eig), 1e-3 * fabs(si.eig[si.ndof - 1])));
    }
    printf("   %d stable and %d unstable states: worst |g . dir| / |g||dir| %.2e, Rayleigh quotient vs min_eig %.2e\n",
           nst, nun, wtan, wray);
    EXPECT_TRUE(nst + nun >= 8);
    EXPECT_TRUE(wtan < 1e-10);
    EXPECT_TRUE(wray < 1e-9);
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
    test_sym_eig(&rng);
    test_null_space();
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
