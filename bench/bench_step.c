/* bench_step.c - cost of one Newton step of mft.h, as ratios measured side by
 * side in one run (machines here are shared and noisy: compare ratios, not
 * seconds).
 *
 *   cc -std=c99 -O2 -I. bench/bench_step.c -lm [-DMFT_USE_LAPACKE -llapacke]
 *   ./a.out [reps]
 *
 * For N = 2, 6, 12, 24 modules of the Table S1 MFT at a loaded, generic state
 * it times: the residual alone, residual + analytic Jacobian (the assembly),
 * the built-in LU solve, the built-in Gauss-Newton normal-equation Cholesky
 * solve, and (with MFT_USE_LAPACKE) LAPACKE_dgesv / LAPACKE_dposv on the same
 * systems, plus one whole mft_newton solve of a load step. Every figure is the
 * median over `reps` repetitions of a batch, divided by the median assembly
 * time at N = 6, measured in the same run. Nothing here asserts a time.
 */
#define MFT_IMPLEMENTATION
#include "../mft.h"

#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#ifdef MFT_USE_LAPACKE
#define HAVE_LAPACK 1
#else
#define HAVE_LAPACK 0
#endif

/* CPU time (C99 has no portable wall clock); ratios are what is reported */
static double now(void) { return (double)clock() / CLOCKS_PER_SEC; }

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

enum { K_RES, K_ASM, K_LU, K_GN, K_LLU, K_LCH, K_NEWTON, K_COUNT };
static const char *kname[K_COUNT] = {"residual", "assembly", "LU solve", "GN Cholesky", "LAPACK gesv", "LAPACK posv",
                                     "Newton step solve"};

typedef struct bench_case {
    mft_model M;
    mft_load  L;
    int       nx;
    double   *x, *r, *J, *A, *b, *ws;
    int      *piv;
} bench_case;

static void setup(bench_case *c, int N)
{
    mft_config cfg = mft_config_default();
    mft_qs_opts qo;
    mft_history h;
    cfg.n_modules = N;
    mft_model_init(&c->M, &cfg, NULL, 0);
    memset(&c->L, 0, sizeof c->L);
    c->L.Fz = 0.8;
    c->nx = mft_model_nx(&c->M, MFT_CONTROL_FORCE);
    c->x = (double *)malloc(sizeof(double) * (size_t)c->nx);
    c->r = (double *)malloc(sizeof(double) * (size_t)c->nx);
    c->b = (double *)malloc(sizeof(double) * (size_t)c->nx);
    c->J = (double *)malloc(sizeof(double) * (size_t)c->nx * (size_t)c->nx);
    c->A = (double *)malloc(sizeof(double) * (size_t)c->nx * (size_t)c->nx);
    c->piv = (int *)malloc(sizeof(int) * (size_t)c->nx);
    c->ws = (double *)malloc(mft_newton_workspace_size(c->nx));
    /* a converged state at 0.8 N (a generic point of the ramp) */
    memset(&qo, 0, sizeof qo);
    qo.nsteps = 8;
    qo.load_end.Fz = 0.8;
    mft_history_alloc(&h, &c->M, MFT_CONTROL_FORCE, 9);
    mft_quasistatic(&c->M, &qo, &h);
    memcpy(c->x, h.rec[h.count - 1].x, sizeof(double) * (size_t)c->nx);
    mft_history_free(&h);
    mft_residual(&c->M, &c->L, c->x, c->r, c->J);
}

/* A = J^T J + 1e-12 I, b = -J^T (r + 1e-3): the Gauss-Newton system, built
 * the same way for the built-in and the LAPACK Cholesky */
static void normal_equations(bench_case *c)
{
    int n = c->nx, a, bb, kk;
    for (a = 0; a < n; ++a)
        for (bb = a; bb < n; ++bb) {
            double s = 0.0;
            for (kk = 0; kk < n; ++kk) s += c->J[kk * n + a] * c->J[kk * n + bb];
            c->A[a * n + bb] = c->A[bb * n + a] = s + (a == bb ? 1e-12 : 0.0);
        }
    for (a = 0; a < n; ++a) {
        double s = 0.0;
        for (kk = 0; kk < n; ++kk) s -= c->J[kk * n + a] * (c->r[kk] + 1e-3);
        c->b[a] = s;
    }
}

/* time one batch of kernel k, return seconds per call */
static double run(bench_case *c, int k, int batch)
{
    int i, n = c->nx, j;
    double t0 = now(), sink = 0.0;
    for (i = 0; i < batch; ++i) {
        switch (k) {
        case K_RES: mft_residual(&c->M, &c->L, c->x, c->r, NULL); sink += c->r[0]; break;
        case K_ASM: mft_residual(&c->M, &c->L, c->x, c->r, c->J); sink += c->J[0]; break;
        case K_LU:
            memcpy(c->A, c->J, sizeof(double) * (size_t)n * (size_t)n);
            for (j = 0; j < n; ++j) c->b[j] = -c->r[j] + 1e-3;
            mft_lu_solve(n, c->A, c->b, c->piv);
            sink += c->b[0];
            break;
        case K_GN: /* normal equations, then Cholesky (as MFT_SOLVER_GN_CHOLESKY) */
            normal_equations(c);
            mft_cholesky_solve(n, c->A, c->b);
            sink += c->b[0];
            break;
#ifdef MFT_USE_LAPACKE
        case K_LLU:
            memcpy(c->A, c->J, sizeof(double) * (size_t)n * (size_t)n);
            for (j = 0; j < n; ++j) c->b[j] = -c->r[j] + 1e-3;
            LAPACKE_dgesv(LAPACK_ROW_MAJOR, n, 1, c->A, n, c->piv, c->b, 1);
            sink += c->b[0];
            break;
        case K_LCH:
            normal_equations(c);
            LAPACKE_dposv(LAPACK_ROW_MAJOR, 'U', n, 1, c->A, n, c->b, 1);
            sink += c->b[0];
            break;
#endif
        case K_NEWTON: {
            /* one load step: 0.8 -> 0.82 N from the converged state */
            double *x = c->A; /* scratch, nx doubles */
            mft_load L2 = c->L;
            mft_solve_info inf;
            L2.Fz = 0.82;
            memcpy(x, c->x, sizeof(double) * (size_t)n);
            mft_newton(&c->M, &L2, x, NULL, &inf, c->ws);
            sink += x[0];
            break;
        }
        default: break;
        }
    }
    if (sink == 12345.678) printf(" ");
    return (now() - t0) / batch;
}

int main(int argc, char **argv)
{
    static const int Ns[4] = {2, 6, 12, 24};
    int reps = argc > 1 ? atoi(argv[1]) : 7, in, k, r;
    double med[4][K_COUNT], base;
    if (reps < 3) reps = 3;
    printf("mft.h %s solver step micro-benchmark (median of %d batches, ratios to the N = 6 assembly)\n",
           mft_version(), reps);
    for (in = 0; in < 4; ++in) {
        bench_case c;
        double *t = (double *)malloc(sizeof(double) * (size_t)reps);
        setup(&c, Ns[in]);
        for (k = 0; k < K_COUNT; ++k) {
            int batch = 1;
            if ((k == K_LLU || k == K_LCH) && !HAVE_LAPACK) { med[in][k] = -1.0; continue; }
            /* size the batch to ~20 ms */
            while (run(&c, k, batch) * batch < 0.02 && batch < (1 << 20)) batch *= 2;
            for (r = 0; r < reps; ++r) t[r] = run(&c, k, batch);
            qsort(t, (size_t)reps, sizeof(double), cmp);
            med[in][k] = t[reps / 2];
        }
        free(t); free(c.x); free(c.r); free(c.b); free(c.J); free(c.A); free(c.piv); free(c.ws);
    }
    base = med[1][K_ASM];
    printf("\n%-18s", "N modules (nx)");
    for (in = 0; in < 4; ++in) printf("  %5d (%3d)", Ns[in], 9 * Ns[in] - 2);
    printf("\n");
    for (k = 0; k < K_COUNT; ++k) {
        printf("%-18s", kname[k]);
        for (in = 0; in < 4; ++in) {
            if (med[in][k] < 0.0) printf("  %11s", "n/a");
            else printf("  %11.3f", med[in][k] / base);
        }
        printf("\n");
    }
    printf("\n(1.000 = %.3g s, the residual + Jacobian assembly at N = 6, on this machine and in this run;\n"
           " n/a: built without -DMFT_USE_LAPACKE -llapacke)\n", base);
    printf("dense kernels scale as nx^3; the assembly as nx^2 (dense Jacobian fill) plus N^2 chain terms.\n");
    return 0;
}
