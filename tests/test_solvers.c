/* test_solvers.c - dense kernels and the Newton solvers (sections 10-11). */
#include "mft.h"
#include "tests/mft_test.h"
#include "tests/test_common.h"

static void test_kernels(void)
{
    mft_test_rng rng = {31337};
    int n, rep, i, j, k;
    static double A[40 * 40], A0[40 * 40], V[40 * 40];
    double b[40], b0[40], eig[40];
    int piv[40];
    TEST_SECTION("LU, Cholesky, symmetric eigenvalues on random matrices (residual checks)");
    for (rep = 0; rep < 6; ++rep) {
        double res = 0.0, nb = 0.0;
        n = 3 + 7 * rep;
        for (i = 0; i < n * n; ++i) A0[i] = A[i] = mft_test_uniform(&rng, -1, 1);
        for (i = 0; i < n; ++i) b0[i] = b[i] = mft_test_uniform(&rng, -1, 1);
        EXPECT_EQ_INT(mft_lu_solve(n, A, b, piv), MFT_OK);
        for (i = 0; i < n; ++i) {
            double s = -b0[i];
            for (k = 0; k < n; ++k) s += A0[i * n + k] * b[k];
            res = fmax(res, fabs(s)); nb = fmax(nb, fabs(b[i]));
        }
        EXPECT_TRUE(res < 1e-12 * (1.0 + nb) * n);
        /* SPD: B^T B + I */
        for (i = 0; i < n; ++i)
            for (j = 0; j < n; ++j) {
                double s = (i == j);
                for (k = 0; k < n; ++k) s += A0[k * n + i] * A0[k * n + j];
                A[i * n + j] = s;
            }
        memcpy(V, A, sizeof(double) * (size_t)(n * n));
        for (i = 0; i < n; ++i) b[i] = b0[i];
        EXPECT_EQ_INT(mft_cholesky_solve(n, A, b), MFT_OK);
        res = 0.0;
        for (i = 0; i < n; ++i) {
            double s = -b0[i];
            for (k = 0; k < n; ++k) s += V[i * n + k] * b[k];
            res = fmax(res, fabs(s));
        }
        EXPECT_TRUE(res < 1e-11 * n);
        /* eigen: ||S v - lambda v|| */
        memcpy(A, V, sizeof(double) * (size_t)(n * n));
        memcpy(A0, V, sizeof(double) * (size_t)(n * n));
        mft_sym_eig(n, A, eig, V);
        res = 0.0;
        for (j = 0; j < n; ++j)
            for (i = 0; i < n; ++i) {
                double s = -eig[j] * V[i * n + j];
                for (k = 0; k < n; ++k) s += A0[i * n + k] * V[k * n + j];
                res = fmax(res, fabs(s));
            }
        EXPECT_TRUE(res < 1e-10 * eig[n - 1]);
        for (j = 1; j < n; ++j) EXPECT_TRUE(eig[j] >= eig[j - 1]);
        EXPECT_TRUE(eig[0] >= 1.0 - 1e-10); /* B^T B + I >= I */
    }
    /* a singular matrix is reported */
    {
        double S[9] = {1, 2, 3, 2, 4, 6, 1, 0, 1}, r[3] = {1, 1, 1};
        EXPECT_EQ_INT(mft_lu_solve(3, S, r, piv), MFT_ERR_SINGULAR);
    }
}

static void solve_with(const mft_model *M, const mft_load *L, const double *x0, int solver, double *x, int *st)
{
    mft_newton_opts o = mft_newton_opts_default();
    mft_solve_info inf;
    int n = mft_model_nx(M, L->control);
    o.solver = solver;
    o.tol_res = 1e-12;
    memcpy(x, x0, sizeof(double) * (size_t)n);
    *st = mft_newton(M, L, x, &o, &inf, NULL);
}

static void test_newton(void)
{
    mft_model M;
    mft_load L;
    double x0[200], xa[200], xb[200], d;
    int st, i, n, p;
    const double Fs[3] = {0.5, 1.0, 1.6};
    TEST_SECTION("Newton LU vs Gauss-Newton Cholesky (and LAPACKE) on Table S1 problems");
    tc_model(&M, 6, NULL, NULL, 0);
    n = mft_model_nx(&M, MFT_CONTROL_FORCE);
    for (p = 0; p < 3; ++p) {
        memset(&L, 0, sizeof L);
        L.Fz = Fs[p];
        mft_reference(&M, MFT_CONTROL_FORCE, x0, NULL);
        if (p == 2) for (i = 0; i + 1 < M.N; ++i) x0[3 * M.N + i] = 1.8; /* start on the open branch */
        solve_with(&M, &L, x0, MFT_SOLVER_LU, xa, &st);
        EXPECT_EQ_INT(st, MFT_OK);
        solve_with(&M, &L, x0, MFT_SOLVER_GN_CHOLESKY, xb, &st);
        EXPECT_EQ_INT(st, MFT_OK);
        d = 0.0;
        for (i = 0; i < M.nq; ++i) d = fmax(d, fabs(xa[i] - xb[i]));
        printf("   F = %.2f N: max |q_LU - q_GN| = %.2e\n", Fs[p], d);
        EXPECT_NEAR(d, 0.0, 1e-10);
#ifdef MFT_USE_LAPACKE
        solve_with(&M, &L, x0, MFT_SOLVER_LAPACK_LU, xb, &st);
        EXPECT_EQ_INT(st, MFT_OK);
        d = 0.0;
        for (i = 0; i < n; ++i) d = fmax(d, fabs(xa[i] - xb[i]));
        printf("   F = %.2f N: max |x_LU - x_LAPACK_LU| = %.2e\n", Fs[p], d);
        EXPECT_NEAR(d, 0.0, 1e-10);
        solve_with(&M, &L, x0, MFT_SOLVER_LAPACK_CHOL, xb, &st);
        EXPECT_EQ_INT(st, MFT_OK);
        solve_with(&M, &L, x0, MFT_SOLVER_GN_CHOLESKY, xa, &st);
        d = 0.0;
        for (i = 0; i < n; ++i) d = fmax(d, fabs(xa[i] - xb[i]));
        printf("   F = %.2f N: max |x_GN - x_LAPACK_CHOL| = %.2e\n", Fs[p], d);
        EXPECT_NEAR(d, 0.0, 1e-10);
#else
        solve_with(&M, &L, x0, MFT_SOLVER_LAPACK_LU, xb, &st);
        EXPECT_EQ_INT(st, MFT_ERR_UNSUPPORTED);
        solve_with(&M, &L, x0, MFT_SOLVER_LAPACK_CHOL, xb, &st);
        EXPECT_EQ_INT(st, MFT_ERR_UNSUPPORTED);
#endif
    }
    /* cannot converge: max_iter = 1, no fallback, at the snap */
    {
        mft_newton_opts o = mft_newton_opts_default();
        mft_solve_info inf;
        int fin = 1;
        o.max_iter = 1;
        o.no_fallback = 1;
        memset(&L, 0, sizeof L);
        L.Fz = 1.3;
        mft_reference(&M, MFT_CONTROL_FORCE, x0, NULL);
        EXPECT_EQ_INT(mft_newton(&M, &L, x0, &o, &inf, NULL), MFT_ERR_NOT_CONVERGED);
        EXPECT_EQ_INT(inf.status, MFT_ERR_NOT_CONVERGED);
        for (i = 0; i < n; ++i) fin &= x0[i] == x0[i] && x0[i] - x0[i] == 0.0;
        EXPECT_TRUE(fin);
        EXPECT_TRUE(inf.res_norm == inf.res_norm);
    }
}

int main(void)
{
#ifdef MFT_USE_LAPACKE
    printf("test_solvers (mft %s, with LAPACKE)\n", mft_version());
#else
    printf("test_solvers (mft %s, built-in only)\n", mft_version());
#endif
    test_kernels();
    test_newton();
    return mft_test_report();
}
