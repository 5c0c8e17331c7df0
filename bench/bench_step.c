/* bench_step.c - cost of the solver pieces of mft.h against N, as ratios to
 * the dense built-in path measured side by side in the same run (machines
 * here are shared and noisy: compare ratios, not seconds).
 *
 *   cc -std=c99 -O2 -I. bench/bench_step.c -lm [-DMFT_USE_LAPACKE -llapacke]
 *   ./a.out [reps [csv [svg]]]      (make bench: reps 5, out/bench_step.*)
 *
 * For the Table S1 MFT of N = 2, 6, 24, 64, 128, 1024 modules at a
 * converged state under an end force of 0.8 N it times, per back end (dense
 * built-in LU, structured band LU, LAPACKE dgetrf/dgetrs when built with it):
 *   assembly   residual + Jacobian (dense matrix or band)
 *   factor     copy, equilibration and LU factorization (dense: over the
 *              non-zero entries, as the Newton loop does)
 *   solve      the triangular solves of one right-hand side
 *   iteration  one Newton iteration: factor + solve + assembly at the new point
 *   load step  a whole mft_newton solve of the step 0.80 -> 0.82 N
 * and, per solver choice, the 10-step ramp 0 -> 0.8 N (mft_quasistatic) and
 * the S11 sweep (mft_sweep, N = 4, 128 combinations, the law of
 * examples/s11_sweep.c). Each figure is the median of `reps` batches (each
 * batch >= 20 ms of CPU) with the min and max; the ratio column divides the
 * dense built-in median by the other one (> 1: faster than dense). The dense
 * path is not run above N = 128 (O(N^2) memory, O(N^3) time). Nothing here
 * asserts a time. The CSV holds every figure; the SVG plots the medians
 * against N on log-log axes (examples/mft_svg.h). The fitted exponent of
 * the structured load step and iteration between N = 64 and 1024 comes
 * from batches of the two sizes run alternately (median and range of the
 * per-pair exponents), so that a change of the machine's load between the
 * two sizes does not enter it. */
#ifndef MFT_MAX_MODULES
#define MFT_MAX_MODULES 1024 /* the fixed arrays of mft_config / mft_model */
#endif
#define MFT_IMPLEMENTATION
#include "../mft.h"
#include "../examples/mft_svg.h"

#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#ifdef MFT_USE_LAPACKE
#define HAVE_LAPACK 1
#else
#define HAVE_LAPACK 0
#endif

#define NN 6
static const int Ns[NN] = {2, 6, 24, 64, 128, 1024};
enum { I64 = 3, I128 = 4, I1024 = 5 }; /* rows of Ns the summary reads */
#define DENSE_MAX_N 128

/* CPU time (C99 has no portable wall clock); ratios are what is reported */
static double now(void) { return (double)clock() / CLOCKS_PER_SEC; }
static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

enum { B_DENSE, B_BAND, B_LAPACK, B_COUNT };
static const char *bname[B_COUNT] = {"dense", "structured", "lapacke"};
enum { K_ASM, K_FAC, K_SOL, K_ITER, K_STEP, K_RAMP, K_SWEEP, K_COUNT };
static const char *kname[K_COUNT] = {"assembly", "factor", "solve", "iteration", "load step", "ramp", "sweep"};

typedef struct bcase {
    mft_model M;
    mft_load  L;
    int       nx, backend;
    double   *x, *xs, *r, *ws;
    int      *lists; /* dense: the LU's lists of non-zero entries (nx*nx + 2 nx ints) */
    mft__nws  w;
} bcase;

static double sink_;

static int setup(bcase *c, int N, int backend)
{
    mft_qs_opts qo;
    mft_history h;
    mft_config cfg = mft_config_default();
    int solver = backend == B_BAND ? MFT_SOLVER_STRUCTURED : MFT_SOLVER_DENSE_LU, st;
    cfg.n_modules = N;
    if (mft_model_init(&c->M, &cfg, NULL, 0) != MFT_OK) return -1;
    memset(&c->L, 0, sizeof c->L);
    c->L.Fz = 0.8;
    c->backend = backend;
    c->nx = mft_model_nx(&c->M, MFT_CONTROL_FORCE);
    c->x = (double *)malloc(sizeof(double) * (size_t)c->nx * 3);
    c->xs = c->x + c->nx; c->r = c->xs + c->nx;
    c->ws = (double *)malloc(mft_newton_workspace_size_solver(c->nx, solver));
    c->lists = backend == B_DENSE ? (int *)malloc(sizeof(int) * ((size_t)c->nx * (size_t)c->nx + 2 * (size_t)c->nx)) : NULL;
    if (backend == B_DENSE && !c->lists) return -1;
    if (!c->x || !c->ws) return -1;
    if (backend == B_BAND) st = mft__nws_layout_band(&c->w, c->ws, &c->M, MFT_CONTROL_FORCE);
    else { mft__nws_layout(&c->w, c->ws, c->nx); st = MFT_OK; }
    if (st != MFT_OK) return -1;
    /* a converged state at 0.8 N (a generic point of the ramp), found with
     * the structured path at every N */
    memset(&qo, 0, sizeof qo);
    qo.nsteps = 8;
    qo.load_end.Fz = 0.8;
    qo.newton.solver = MFT_SOLVER_STRUCTURED;
    mft_history_alloc(&h, &c->M, MFT_CONTROL_FORCE, 9);
    mft_quasistatic(&c->M, &qo, &h, NULL);
    memcpy(c->x, h.rec[h.count - 1].x, sizeof(double) * (size_t)c->nx);
    mft_history_free(&h);
    return mft__nws_residual(&c->M, &c->L, c->x, c->w.r, c->w.J, &c->w);
}

static void teardown(bcase *c) { free(c->x); free(c->ws); free(c->lists); }

static void assemble(bcase *c) { mft__nws_residual(&c->M, &c->L, c->x, c->r, c->w.N2, &c->w); sink_ += c->r[0]; }

static void factor(bcase *c)
{
    mft__nws *w = &c->w;
    memcpy(w->A, w->J, sizeof(double) * mft__nws_jsize(w, c->nx));
    if (c->backend == B_BAND) mft__band_factor(&w->L, w->A, w->rs, w->cs, w->piv);
    else if (c->backend == B_DENSE) {
        /* as the Newton loop's dense step: equilibrated, then the LU over
         * the non-zero entries (its lists in c->lists) */
        int i, nn = c->nx * c->nx;
        double amax = 0.0;
        mft__dense_scale(c->nx, w->A, w->rs, w->cs);
        for (i = 0; i < nn; ++i) if (fabs(w->A[i]) > amax) amax = fabs(w->A[i]);
        mft__lu_factor_amax(c->nx, w->A, w->piv, amax, c->lists);
    }
#ifdef MFT_USE_LAPACKE
    else LAPACKE_dgetrf(LAPACK_ROW_MAJOR, c->nx, c->nx, w->A, c->nx, w->piv);
#endif
}

static void solve(bcase *c)
{
    mft__nws *w = &c->w;
    int i, n = c->nx;
    if (c->backend == B_BAND) mft__band_fsolve(&w->L, w->A, w->rs, w->cs, w->piv, w->r, -1.0, w->dx, w->re);
    else if (c->backend == B_DENSE) {
        for (i = 0; i < n; ++i) w->dx[i] = -w->r[i] * w->rs[i];
        mft__lu_apply(n, w->A, w->piv, w->dx, c->lists);
        for (i = 0; i < n; ++i) w->dx[i] *= w->cs[i];
    }
#ifdef MFT_USE_LAPACKE
    else {
        for (i = 0; i < n; ++i) w->dx[i] = -w->r[i];
        LAPACKE_dgetrs(LAPACK_ROW_MAJOR, 'N', n, 1, w->A, n, w->piv, w->dx, 1);
    }
#endif
    sink_ += w->dx[0];
}

static void load_step(bcase *c)
{
    mft_newton_opts o = mft_newton_opts_default();
    mft_solve_info inf;
    mft_load L2 = c->L;
    o.solver = c->backend == B_BAND ? MFT_SOLVER_STRUCTURED : c->backend == B_DENSE ? MFT_SOLVER_DENSE_LU : MFT_SOLVER_LAPACK_LU;
    L2.Fz = 0.82;
    memcpy(c->xs, c->x, sizeof(double) * (size_t)c->nx);
    mft_newton(&c->M, &L2, c->xs, &o, &inf, c->ws);
    sink_ += c->xs[0];
}

static void ramp(bcase *c)
{
    mft_qs_opts qo;
    mft_history h;
    memset(&qo, 0, sizeof qo);
    qo.nsteps = 10;
    qo.load_end.Fz = 0.8;
    qo.newton.solver = c->backend == B_BAND ? MFT_SOLVER_STRUCTURED : c->backend == B_DENSE ? MFT_SOLVER_DENSE_LU : MFT_SOLVER_LAPACK_LU;
    mft_history_alloc(&h, &c->M, MFT_CONTROL_FORCE, 11);
    mft_quasistatic(&c->M, &qo, &h, NULL);
    sink_ += h.rec[h.count - 1].end.uz;
    mft_history_free(&h);
}

static void sweep(int backend)
{
    static mft_state st[256];
    mft_config cfg = mft_config_default();
    mft_model M;
    mft_sweep_opts so;
    mft_sweep_info info;
    double kh[3] = {1.3, -1.0, 1.3}, bh[2] = {0.2, 1.3};
    cfg.n_modules = 4;
    mft_law_trilinear(&cfg.helic_default, kh, bh);
    mft_model_init(&M, &cfg, NULL, 0);
    memset(&so, 0, sizeof so);
    so.newton.solver = backend == B_BAND ? MFT_SOLVER_STRUCTURED : backend == B_DENSE ? MFT_SOLVER_DENSE_LU : MFT_SOLVER_LAPACK_LU;
    {
        int ns = 0;
        if (mft_sweep(&M, &so, st, 256, &ns, NULL, &info, NULL) == MFT_OK) sink_ += ns;
    }
}

static void kernel(bcase *c, int k)
{
    switch (k) {
    case K_ASM: assemble(c); break;
    case K_FAC: factor(c); break;
    case K_SOL: solve(c); break;
    case K_ITER: factor(c); solve(c); assemble(c); break;
    case K_STEP: load_step(c); break;
    case K_RAMP: ramp(c); break;
    case K_SWEEP: sweep(c->backend); break;
    default: break;
    }
}

/* median, min, max seconds per call over reps batches of >= 20 ms */
static void timeit(bcase *c, int k, int reps, double out[3])
{
    double *t = (double *)malloc(sizeof(double) * (size_t)reps), t0;
    int batch = 1, i, r;
    if (k == K_SOL) factor(c);
    for (;;) {
        t0 = now();
        for (i = 0; i < batch; ++i) kernel(c, k);
        if (now() - t0 >= 0.02 || batch >= (1 << 22)) break;
        batch *= 2;
    }
    for (r = 0; r < reps; ++r) {
        t0 = now();
        for (i = 0; i < batch; ++i) kernel(c, k);
        t[r] = (now() - t0) / batch;
    }
    qsort(t, (size_t)reps, sizeof(double), cmp);
    out[0] = t[reps / 2]; out[1] = t[0]; out[2] = t[reps - 1];
    free(t);
}

static double T[NN][B_COUNT][K_COUNT][3]; /* < 0: not run */

static int runs(int in, int b, int k)
{
    int N = Ns[in];
    if (b == B_LAPACK && !HAVE_LAPACK) return 0;
    if (b != B_BAND && N > DENSE_MAX_N) return 0;
    if (k == K_RAMP && b != B_BAND && N > 24) return 0;
    if (k == K_SWEEP && in != 0) return 0; /* one sweep (N = 4), listed on the first row */
    return 1;
}

/* log10 of the medians against log10 N: colour = back end, dash = piece */
static void svg(const char *path)
{
    static const char *col[B_COUNT] = {"#c0392b", "#1f6fb2", "#27ae60"};
    static const int kk[4] = {K_ASM, K_FAC, K_SOL, K_STEP};
    msvg g;
    msvg_plot p;
    double lo = 0.0, hi = -12.0;
    int in, b, j;
    for (in = 0; in < NN; ++in)
        for (b = 0; b < B_COUNT; ++b)
            for (j = 0; j < 4; ++j) {
                double v = T[in][b][kk[j]][0];
                if (v <= 0.0) continue;
                if (log10(v) < lo) lo = log10(v);
                if (log10(v) > hi) hi = log10(v);
            }
    lo = floor(lo); hi = ceil(hi);
    if (!msvg_open(&g, path, 820, 520)) { printf("cannot write %s\n", path); return; }
    msvg_title(&g, "mft.h solver cost against N: CPU seconds per call, medians (bench/bench_step.c)",
               "log10 on both axes; colour: back end, dash: piece; dense stops at N = 128");
    msvg_plot_begin(&p, &g, 80, 70, 520, 380, log10(2.0) - 0.1, log10(1024.0) + 0.1, lo, hi, "log10 N (modules)",
                    "log10 CPU seconds per call", NULL);
    for (b = 0; b < B_COUNT; ++b)
        for (j = 0; j < 4; ++j) {
            double x[NN], y[NN];
            int n = 0;
            msvg_style st = j == 0 ? msvg_solid(col[b], 2.0) : j == 1 ? msvg_dashed(col[b], 2.0)
                          : j == 2 ? msvg_dotted(col[b], 2.0) : msvg_solid(col[b], 3.5);
            for (in = 0; in < NN; ++in) {
                double v = T[in][b][kk[j]][0];
                if (v <= 0.0) continue;
                x[n] = log10((double)Ns[in]); y[n] = log10(v); ++n;
            }
            if (n > 0) msvg_curve(&p, x, y, n, st);
        }
    p.legend_at = MSVG_LEGEND_RIGHT;
    for (b = 0; b < B_COUNT; ++b) msvg_legend(&p, msvg_solid(col[b], 3.0), bname[b]);
    msvg_legend(&p, msvg_solid("#444", 2.0), "assembly");
    msvg_legend(&p, msvg_dashed("#444", 2.0), "factorization");
    msvg_legend(&p, msvg_dotted("#444", 2.0), "solve");
    msvg_legend(&p, msvg_solid("#444", 3.5), "load step");
    msvg_plot_end(&p);
    if (!msvg_close(&g)) printf("cannot write %s\n", path);
}

/* the exponent of piece k of the structured path between N = 64 and 1024
 * from reps pairs of batches run one after the other: median, min, max */
static void paired_exponent(int k, int reps, double out[3])
{
    bcase a, b;
    double *e = (double *)malloc(sizeof(double) * (size_t)reps);
    int na = 1, r, i;
    if (!e || setup(&a, 64, B_BAND) != MFT_OK || setup(&b, 1024, B_BAND) != MFT_OK) { out[0] = out[1] = out[2] = -1.0; free(e); return; }
    for (;;) {
        double t0 = now();
        for (i = 0; i < na; ++i) kernel(&a, k);
        if (now() - t0 >= 0.05 || na >= (1 << 20)) break;
        na *= 2;
    }
    for (r = 0; r < reps; ++r) {
        int nb = na / 16 > 0 ? na / 16 : 1;
        double t0 = now(), ta, tb;
        for (i = 0; i < na; ++i) kernel(&a, k);
        ta = (now() - t0) / na;
        t0 = now();
        for (i = 0; i < nb; ++i) kernel(&b, k);
        tb = (now() - t0) / nb;
        e[r] = log(tb / ta) / log(1024.0 / 64.0);
    }
    qsort(e, (size_t)reps, sizeof(double), cmp);
    out[0] = e[reps / 2]; out[1] = e[0]; out[2] = e[reps - 1];
    teardown(&a); teardown(&b);
    free(e);
}

int main(int argc, char **argv)
{
    int reps = argc > 1 ? atoi(argv[1]) : 5, in, b, k;
    const char *csv = argc > 2 ? argv[2] : "bench_step.csv", *svgp = argc > 3 ? argv[3] : "bench_step.svg";
    FILE *f;
    if (reps < 3) reps = 3;
    printf("mft.h %s solver cost against N: median [min, max] CPU s per call over %d batches;\n"
           "ratio = dense built-in median / this median, same run (> 1: faster than dense)\n\n", mft_version(), reps);
    for (in = 0; in < NN; ++in)
        for (b = 0; b < B_COUNT; ++b) {
            bcase c;
            int need = 0;
            for (k = 0; k < K_COUNT; ++k) { T[in][b][k][0] = -1.0; need |= runs(in, b, k); }
            if (!need) continue;
            if (setup(&c, Ns[in], b) != MFT_OK) { printf("setup failed N=%d %s\n", Ns[in], bname[b]); continue; }
            for (k = 0; k < K_COUNT; ++k)
                if (runs(in, b, k)) timeit(&c, k, reps, T[in][b][k]);
            teardown(&c);
            fprintf(stderr, "  N = %d %s done\n", Ns[in], bname[b]);
        }
    f = fopen(csv, "w");
    if (f) fprintf(f, "N,nx,backend,piece,median_s,min_s,max_s,ratio_to_dense\n");
    printf("%-6s %-11s", "N", "backend");
    for (k = 0; k < K_COUNT; ++k) printf(" %22s", kname[k]);
    printf("\n");
    for (in = 0; in < NN; ++in)
        for (b = 0; b < B_COUNT; ++b) {
            int any = 0;
            for (k = 0; k < K_COUNT; ++k) any |= T[in][b][k][0] > 0.0;
            if (!any) continue;
            printf("%-6d %-11s", Ns[in], bname[b]);
            for (k = 0; k < K_COUNT; ++k) {
                double *t = T[in][b][k], d = T[in][B_DENSE][k][0];
                char cell[64];
                if (t[0] <= 0.0) { printf(" %22s", "-"); continue; }
                if (b != B_DENSE && d > 0.0) snprintf(cell, sizeof cell, "%.2e x%.3g", t[0], d / t[0]);
                else snprintf(cell, sizeof cell, "%.2e", t[0]);
                printf(" %22s", cell);
                if (f)
                    fprintf(f, "%d,%d,%s,%s,%.4e,%.4e,%.4e,%s%.4g\n", Ns[in] == Ns[0] && k == K_SWEEP ? 4 : Ns[in],
                            Ns[in] == Ns[0] && k == K_SWEEP ? 34 : 9 * Ns[in] - 2, bname[b], kname[k], t[0], t[1], t[2],
                            "", d > 0.0 ? d / t[0] : 0.0);
            }
            printf("\n");
        }
    /* the summary figures the README quotes */
    {
        double es[3], ei[3];
        paired_exponent(K_STEP, reps < 7 ? 7 : reps, es);
        paired_exponent(K_ITER, reps < 7 ? 7 : reps, ei);
        printf("\nstructured vs dense at N = 128: load step x%.3g, iteration x%.3g, factor x%.3g, solve x%.3g, assembly x%.3g\n",
               T[I128][B_DENSE][K_STEP][0] / T[I128][B_BAND][K_STEP][0], T[I128][B_DENSE][K_ITER][0] / T[I128][B_BAND][K_ITER][0],
               T[I128][B_DENSE][K_FAC][0] / T[I128][B_BAND][K_FAC][0], T[I128][B_DENSE][K_SOL][0] / T[I128][B_BAND][K_SOL][0],
               T[I128][B_DENSE][K_ASM][0] / T[I128][B_BAND][K_ASM][0]);
        printf("fitted exponent of the structured load step, N = 64 .. 1024: %.3f [%.3f, %.3f] (iteration %.3f [%.3f, %.3f]; "
               "alternating batches)\n", es[0], es[1], es[2], ei[0], ei[1], ei[2]);
        printf("N = 6 iteration / bare factorization: dense %.2f (auto path at N = 6)\n",
               T[1][B_DENSE][K_ITER][0] / T[1][B_DENSE][K_FAC][0]);
        printf("S11 sweep (N = 4, 128 combinations): dense %.2e s, structured %.2e s\n", T[0][B_DENSE][K_SWEEP][0],
               T[0][B_BAND][K_SWEEP][0]);
        if (f) {
            fprintf(f, "64-1024,,structured,exponent load step,%.4f,%.4f,%.4f,\n", es[0], es[1], es[2]);
            fprintf(f, "64-1024,,structured,exponent iteration,%.4f,%.4f,%.4f,\n", ei[0], ei[1], ei[2]);
            fclose(f);
        }
    }
    printf("\nCSV: %s   plot: %s (dense stops at N = %d: O(N^2) memory, O(N^3) time)\n", csv, svgp, DENSE_MAX_N);
    svg(svgp);
    return sink_ == 12345.678;
}
