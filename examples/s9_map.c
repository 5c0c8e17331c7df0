/* S9 displacement-controlled stability map at b = cot(beta) = 0.58 (beta =
 * 60 deg) for the Table S1 semi-bistable MFT (N = 6, linear helical law,
 * trilinear circular law, SPC/TPC alternating, H = 2 pi R), stiffness ratio
 * C = k_helic / 0.9 (k_helic varied, circular law fixed).
 *
 * For each C the equilibrium branches over the prescribed end displacement
 * uz in [0.02, 8] mm are traced by pseudo-arclength continuation
 * (mft_continue, MFT_PARAM_UZ), stable and unstable parts alike, through
 * limit points (uz turns: snap-backs) and branch points:
 *   (a) seeds: the 2^(N-1) circular fold-state combinations (helical folds
 *       closed: a linear helical law has no open phase), solved by plain
 *       Newton at uz = 0.02, 2, 4, 6, 8 mm (a seed on which it fails is
 *       relaxed unloaded first); a seed equilibrium that lies on a branch
 *       already traced is dropped, any other starts a new branch, traced
 *       both ways until it leaves [0.02, 8] mm, closes, or 800 steps;
 *   (b) branch switching at every located branch point (both senses of the
 *       critical mode, the reduced-Hessian mode nearest zero); a switched
 *       path whose 4th and 8th points lie on branches already traced is
 *       dropped; a simple branch point (one eigenvalue crossing zero) that
 *       another path crosses with a distinct tangent and locates too is not
 *       probed: both branches through it are traced;
 *   (c) the seeds of (a) at the other 28 displacements of the grid, solved
 *       by the paths' corrector (mft_cont_solve: plain Newton, given up
 *       within 6 iterations where it does not converge), then (b) on the
 *       paths they add.
 * A path stops where it leaves the admissible set, or where two checks in a
 * row (every 4th point) find it on a branch already traced (one hit can be a
 * crossing of two branches, past which the path is new).
 * The equilibria at the 33 displacements of the former map are where the
 * branches cross them (each crossing corrected by Newton at that uz,
 * classified by mft_stability). Admissible = every |phi| <= 1 rad and no
 * contact gap below -1e-3 mm (drawn grey, not counted, otherwise).
 *
 * With --compare the former map (isolated Newton solves from fold-state
 * seeds, the previous displacement's roots and deflation, kept below as
 * old_map: the reference set under the current model) is run too, each of
 * its equilibria is looked up among the branch crossings, and each one that
 * is not is accounted for: the branch through it is traced both ways (drawn
 * green) and how its two ends stop, the active contacts at it and their
 * changes and the branch points along each half say why the map did not
 * reach it (s9_map_missed.csv, one row each).
 *
 *   cc -O2 -I.. s9_map.c -lm && ./a.out [outdir] [--compare] [--quiet]
 *   (progress on stderr unless --quiet)
 * Writes s9_map.csv (branch crossings), s9_branches.csv (the traced points)
 * and s9_map.svg; with --compare also s9_map_old.csv and s9_map_missed.csv. */
#if !defined(_WIN32) && !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L /* isatty: a progress line rewritten in place on a terminal */
#endif
#define MFT_IMPLEMENTATION
#include "../mft.h"
#include "mft_svg.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define NU 33
#define NC 5
#define MAXEQ 96
#define MAXB 320    /* traced paths per C (with --compare: and the branches of
                       the former map's equilibria off the map) */
#define BP_TOL 1e-3 /* two located branch points this close (mm, rad, N) are one */
#define BP_COS 0.9  /* secants at a branch point less parallel than this: two branches */
#define PCAP 1600   /* points per path while it is traced (then shrunk) */

typedef struct eq { double x[MFT_STATE_MAX_X + 1]; int stable; double force; char label[20]; } eq;

static const double Cs[NC] = {0.5, 1.0, 1.3 / 0.9, 2.0, 4.0};
static eq found[NC][NU][MAXEQ];   /* the former map's equilibria (--compare) */
static int nfound[NC][NU];
static eq cross[NC][NU][MAXEQ];   /* branch crossings of the grid */
static int ncross[NC][NU];
static int quiet; /* --quiet: no progress line on stderr */
/* CPU time of the continuation map's phases: seeds at 5 / at 28
 * displacements (their Newton solves apart), the two switching passes, the
 * crossings of the grid */
enum { PH_SEED0, PH_SOLVE0, PH_SWITCH0, PH_SEED1, PH_SOLVE1, PH_SWITCH1, PH_CROSS, PH_N };
static clock_t phase[PH_N];

static double grid_uz(int iu) { return iu == 0 ? 0.02 : 8.0 * iu / (NU - 1); }

static double qd(const double *a, const double *b, int n)
{
    double d = 0.0;
    int i;
    for (i = 0; i < n; ++i) if (fabs(a[i] - b[i]) > d) d = fabs(a[i] - b[i]);
    return d;
}

/* Admissible: every element rotation within 1 rad (beyond, the rigid
 * elements would pass through each other and tan(phi) in Eq. 15 runs off)
 * and no contact gap below -1e-3 mm. */
static int admissible(const mft_model *M, const double *x)
{
    int m, j;
    for (m = 0; m < M->N; ++m) {
        double w[2];
        if (fabs(x[3 * m + 1]) > 1.0 || fabs(x[3 * m + 2]) > 1.0) return 0;
        mft_module_elongations(M, x, m, w);
        if (w[1] < -1e-3) return 0;
    }
    for (j = 0; j + 1 < M->N; ++j) {
        double w[4];
        int np = mft_connector_elongations(M, x, j, w), p;
        for (p = 0; p < 2 * np; ++p) if (w[p] < -1e-3) return 0;
    }
    return 1;
}

static double old_map(const char *dir)
{
    char path[512], msg[160];
    int ic, iu, k, totfail = 0, totsolve = 0, ndefl = 0, ndeflnew = 0, nrej = 0;
    double umax = 8.0;
    clock_t t0 = clock();
    FILE *f;
    ex_progress pr;
    snprintf(path, sizeof path, "%s/s9_map_old.csv", dir);
    f = fopen(path, "w");
    if (!f) return -1.0;
    fprintf(f, "C,k_helic,uz,index,label,stable,reaction,min_eig,source\n");
    ex_progress_begin(&pr, "former map (C values)", NC, quiet);
    for (ic = 0; ic < NC; ++ic) {
        mft_config cfg = mft_config_default();
        mft_model M;
        int nx, ncomb;
        mft_law_linear(&cfg.helic_default, 0.9 * Cs[ic]);
        if (mft_model_init(&M, &cfg, msg, sizeof msg) != MFT_OK) { fprintf(stderr, "%s\n", msg); return -1.0; }
        nx = mft_model_nx(&M, MFT_CONTROL_DISP);
        ncomb = 1 << (M.N - 1);
        for (iu = 0; iu < NU; ++iu) {
            /* uz = 0 itself lies inside the contact smoothing (the unloaded
             * tube already has uz ~ 2e-4 mm from eps): start at 0.02 mm */
            double uz = iu == 0 ? 0.02 : umax * iu / (NU - 1);
            mft_load ld;
            int nseed = ncomb + (iu > 0 ? nfound[ic][iu - 1] : 0), s;
            memset(&ld, 0, sizeof ld);
            ld.control = MFT_CONTROL_DISP;
            ld.uz = uz;
            nfound[ic][iu] = 0;
            for (s = 0; s < nseed; ++s) {
                double x[MFT_STATE_MAX_X + 1];
                mft_newton_opts o = mft_newton_opts_default();
                mft_solve_info inf;
                mft_stability_info si;
                int bits[64], dup = 0, j;
                memset(x, 0, sizeof x);
                if (s < ncomb) {
                    unsigned long long code = 0;
                    for (j = 0; j + 1 < M.N; ++j)
                        if ((s >> j) & 1) code |= 1ULL << (2 * M.N - 2 - mft_fold_bit_circular(&M, j));
                    mft_sweep_seed(&M, code, x);
                    x[nx - 1] = 0.0;
                } else memcpy(x, found[ic][iu - 1][s - ncomb].x, sizeof(double) * (size_t)nx);
                o.relax = 0; o.no_fallback = 1; o.max_iter = 80; o.tol_res = 1e-7;
                ++totsolve;
                {
                    double x0[MFT_STATE_MAX_X + 1];
                    memcpy(x0, x, sizeof x0);
                    if (mft_newton(&M, &ld, x, &o, &inf, NULL) != MFT_OK) {
                        /* a fold-state seed can sit on the degenerate contact
                         * point (w0 gradient 0 at q = 0): retry it once with
                         * the core's relaxation fallback (lands on a stable
                         * equilibrium); continuation seeds get plain Newton only */
                        if (s >= ncomb) { ++totfail; continue; }
                        memcpy(x, x0, sizeof x0);
                        x[nx - 1] = 0.0;
                        (void)mft_relax_stable(&M, NULL, x, NULL, NULL, NULL, NULL); /* unloaded, force control */
                        x[nx - 1] = 0.0;
                        if (mft_newton(&M, &ld, x, &o, &inf, NULL) != MFT_OK) { ++totfail; continue; }
                    }
                }
                if (!admissible(&M, x)) { ++nrej; continue; }
                for (j = 0; j < nfound[ic][iu]; ++j) if (qd(found[ic][iu][j].x, x, M.nq) < 1e-5) dup = 1;
                if (dup || nfound[ic][iu] >= MAXEQ) continue;
                if (mft_stability(&M, &ld, x, &si, NULL, NULL) != MFT_OK) continue;
                {
                    eq *e = &found[ic][iu][nfound[ic][iu]++];
                    int nb = mft_fold_states(&M, x, bits);
                    memcpy(e->x, x, sizeof(double) * (size_t)nx);
                    e->stable = si.stable;
                    e->force = -x[nx - 1];
                    mft_state_label(bits, nb, e->label);
                    fprintf(f, "%.6g,%.6g,%.6g,%d,%s,%d,%.9g,%.6g,%s\n", Cs[ic], 0.9 * Cs[ic], uz, nfound[ic][iu] - 1,
                            e->label, e->stable, e->force, si.min_eig, s < ncomb ? "seed" : "continuation");
                }
            }
            /* deflation: from every fold-state seed, Newton on the deflated
             * residual with all roots found so far at this uz */
            for (s = 0; s < ncomb && nfound[ic][iu] < MAXEQ; ++s) {
                double x[MFT_STATE_MAX_X + 1], roots[MAXEQ * (MFT_STATE_MAX_X + 1)];
                mft_newton_opts o = mft_newton_opts_default();
                mft_solve_info inf;
                mft_stability_info si;
                unsigned long long code = 0;
                int j, dup = 0, bits[64];
                for (j = 0; j < nfound[ic][iu]; ++j) memcpy(roots + (size_t)j * (MFT_STATE_MAX_X + 1), found[ic][iu][j].x, sizeof(double) * (size_t)nx);
                for (j = 0; j + 1 < M.N; ++j)
                    if ((s >> j) & 1) code |= 1ULL << (2 * M.N - 2 - mft_fold_bit_circular(&M, j));
                memset(x, 0, sizeof x);
                mft_sweep_seed(&M, code, x);
                x[nx - 1] = 0.0;
                o.max_iter = 80; o.tol_res = 1e-7;
                ++totsolve; ++ndefl;
                if (mft_newton_deflated(&M, &ld, x, roots, nfound[ic][iu], MFT_STATE_MAX_X + 1, &o, &inf, NULL) != MFT_OK) { ++totfail; continue; }
                if (!admissible(&M, x)) { ++nrej; continue; }
                for (j = 0; j < nfound[ic][iu]; ++j) if (qd(found[ic][iu][j].x, x, M.nq) < 1e-5) dup = 1;
                if (dup) continue;
                if (mft_stability(&M, &ld, x, &si, NULL, NULL) != MFT_OK) continue;
                {
                    eq *e = &found[ic][iu][nfound[ic][iu]++];
                    int nb = mft_fold_states(&M, x, bits);
                    memcpy(e->x, x, sizeof(double) * (size_t)nx);
                    e->stable = si.stable;
                    e->force = -x[nx - 1];
                    mft_state_label(bits, nb, e->label);
                    ++ndeflnew;
                    fprintf(f, "%.6g,%.6g,%.6g,%d,%s,%d,%.9g,%.6g,deflation\n", Cs[ic], 0.9 * Cs[ic], uz, nfound[ic][iu] - 1,
                            e->label, e->stable, e->force, si.min_eig);
                }
            }
        }
        {
            int ns = 0, nu = 0;
            for (iu = 0; iu < NU; ++iu)
                for (k = 0; k < nfound[ic][iu]; ++k) { if (found[ic][iu][k].stable) ++ns; else ++nu; }
            printf("old map C = %.3f (k_helic = %.3f): %d stable and %d unstable equilibria over %d displacements\n", Cs[ic],
                   0.9 * Cs[ic], ns, nu, NU);
        }
        ex_progress_step(&pr, ic + 1);
    }
    ex_progress_end(&pr);
    fclose(f);
    printf("old map: %d converged equilibria rejected as inadmissible (|phi| > 1 rad or a gap < -1e-3 mm)\n", nrej);
    printf("old map: %d Newton solves, %d did not converge; deflation: %d runs, %d new equilibria; %.1f s\n", totsolve, totfail,
           ndefl, ndeflnew, (double)(clock() - t0) / CLOCKS_PER_SEC);
    return (double)(clock() - t0) / CLOCKS_PER_SEC;
}

/* ---- the map on continuation ------------------------------------------ */
typedef struct cmap {
    mft_path p[MAXB];
    double lo[MAXB], hi[MAXB]; /* the range of uz over each path's points */
    int np, nseed_new, nseed_on, nswitch, nswitch_new, nswitch_skip;
    int np_map;             /* paths of the map itself (the rest: --compare) */
    int nfold, nbranch, nsolves;
} cmap;
static cmap maps[NC];

static int newton_at(const mft_model *M, double uz, double *x)
{
    mft_load ld;
    mft_newton_opts o = mft_newton_opts_default();
    mft_solve_info inf;
    memset(&ld, 0, sizeof ld);
    ld.control = MFT_CONTROL_DISP;
    ld.uz = uz;
    /* the residual to 1e-9; the step test at 1e-6 spares the iteration that
     * only confirms it (quadratic convergence: the next step would be ~1e-12) */
    o.relax = 0; o.no_fallback = 1; o.max_iter = 40; o.tol_res = 1e-9; o.tol_step = 1e-6;
    return mft_newton(M, &ld, x, &o, &inf, NULL);
}

/* A fold-state seed at uz by the paths' corrector (plain Newton, no line
 * search: a seed that does not converge is given up within a few
 * iterations), to the residual of newton_at in at most 40 iterations. */
static int seed_solve(const mft_model *M, const mft_cont_param *par, double uz, double *x)
{
    mft_cont_opts o = mft_cont_opts_default();
    o.max_iter = 40; o.tol_res = 1e-9;
    return mft_cont_solve(M, par, uz, x, &o, NULL);
}

/* Newton at uz from y, the interpolant of segment i of a traced path (one
 * that is complete: its points stay put and unchanged to the end of the
 * run). With memo the result is kept, keyed by the segment and uz: the seed
 * checks and the crossings of the grid correct the same interpolants at the
 * same displacements again and again, and the same start gives the same
 * result. */
#define MEMO_SLOTS (1 << 15)
#define MEMO_MAX 24000
typedef struct memo_ent { const mft_path_point *seg; double uz; int st; double y[MFT_STATE_MAX_X + 1]; } memo_ent;
static memo_ent *memo_pool;
static int memo_slot[MEMO_SLOTS], memo_n; /* slot: entry + 1, 0 empty */
static long memo_hits;

static int seg_newton(const mft_model *M, const mft_path_point *seg, double uz, double *y, int nx, int memo)
{
    size_t h;
    int st;
    if (!memo) return newton_at(M, uz, y);
    h = ((size_t)seg / sizeof(mft_path_point) * 40503u + (size_t)(uz * 4096.0)) % MEMO_SLOTS;
    for (; memo_slot[h]; h = (h + 1) % MEMO_SLOTS) {
        const memo_ent *e = &memo_pool[memo_slot[h] - 1];
        if (e->seg == seg && e->uz == uz) {
            ++memo_hits;
            if (e->st == MFT_OK) memcpy(y, e->y, sizeof(double) * (size_t)nx);
            return e->st;
        }
    }
    st = newton_at(M, uz, y);
    if (!memo_pool) memo_pool = (memo_ent *)malloc(sizeof(memo_ent) * MEMO_MAX);
    if (memo_pool && memo_n < MEMO_MAX) {
        memo_ent *e = &memo_pool[memo_n++];
        e->seg = seg; e->uz = uz; e->st = st;
        memcpy(e->y, y, sizeof(double) * (size_t)nx);
        memo_slot[h] = memo_n;
    }
    return st;
}

/* Does equilibrium x at uz lie on path P? Segments of P that straddle uz are
 * interpolated, the interpolant (if near enough) is corrected by Newton at
 * uz and compared. memo: P is complete (seg_newton). */
static int on_path(const mft_model *M, const mft_path *P, double uz, const double *x, int nx, int memo)
{
    int i, k;
    double y[MFT_STATE_MAX_X + 1];
    for (i = 0; i + 1 < P->count; ++i) {
        double a = P->pt[i].lambda, b = P->pt[i + 1].lambda, t;
        if ((a - uz) * (b - uz) > 0.0 || a == b) continue;
        t = (uz - a) / (b - a);
        for (k = 0; k < nx; ++k) y[k] = P->pt[i].x[k] + t * (P->pt[i + 1].x[k] - P->pt[i].x[k]);
        /* farther from x than the segment's arc can bow out of its chord
         * (even through a corner step): not this segment */
        if (qd(y, x, M->nq) > 0.2 || qd(y, x, M->nq) > 0.6 * qd(P->pt[i].x, P->pt[i + 1].x, M->nq) + 1e-3) continue;
        if (seg_newton(M, &P->pt[i], uz, y, nx, memo) != MFT_OK) continue;
        if (qd(y, x, M->nq) < 1e-5) return 1;
    }
    return 0;
}

/* memo: at a displacement of the grid (its paths are complete). A path
 * whose points all lie on one side of uz has no segment that straddles it. */
static int on_map(const mft_model *M, const cmap *c, double uz, const double *x, int nx, int memo)
{
    int b;
    for (b = 0; b < c->np; ++b)
        if (uz >= c->lo[b] && uz <= c->hi[b] && on_path(M, &c->p[b], uz, x, nx, memo)) return 1;
    return 0;
}

/* path b is complete: its range of uz for on_map */
static void add_path(cmap *c)
{
    const mft_path *P = &c->p[c->np];
    int i;
    c->lo[c->np] = HUGE_VAL; c->hi[c->np] = -HUGE_VAL;
    for (i = 0; i < P->count; ++i) {
        if (P->pt[i].lambda < c->lo[c->np]) c->lo[c->np] = P->pt[i].lambda;
        if (P->pt[i].lambda > c->hi[c->np]) c->hi[c->np] = P->pt[i].lambda;
    }
    ++c->np;
}

/* A path ends where it leaves the admissible set or runs into a branch
 * already traced (checked every 8th point: the rest of that branch is on
 * the map). */
typedef struct stopper { const mft_model *M; const cmap *c; const mft_path *self; int nx, calls, merged, hits, shits; } stopper;
/* keep only the points traced */
static void shrink(mft_path *P)
{
    mft_path q;
    int i, nx = P->nx;
    if (P->count < 1 || mft_path_alloc(&q, nx, P->count, P->alloc_ctx) != MFT_OK) return;
    for (i = 0; i < P->count; ++i) {
        double *x = q.pt[i].x;
        q.pt[i] = P->pt[i];
        q.pt[i].x = x;
        memcpy(x, P->pt[i].x, sizeof(double) * (size_t)nx);
    }
    q.count = P->count; q.status = P->status; q.stop = P->stop; q.nfold = P->nfold; q.nbranch = P->nbranch;
    q.ncontact = P->ncontact; q.nsolves = P->nsolves;
    mft_path_free(P);
    *P = q;
}

static int stop_check(void *u, double uz, const double *x)
{
    stopper *s = (stopper *)u;
    if (!admissible(s->M, x)) return 1;
    /* on a known branch at two checks in a row: a single hit can be a
     * crossing of two branches (Newton from the known branch's interpolant
     * converging to this path's root next to it), past which this path is
     * new */
    if (++s->calls % 4 == 0) {
        s->hits = on_map(s->M, s->c, uz, x, s->nx, 0) ? s->hits + 1 : 0;
        if (s->hits >= 2) { s->merged = 1; return 1; }
        /* or into its own earlier part (a loop entered at a crossing) */
        if (s->self->count > 40) {
            mft_path head = *s->self;
            head.count -= 30;
            s->shits = on_path(s->M, &head, uz, x, s->nx, 0) ? s->shits + 1 : 0;
            if (s->shits >= 2) { s->merged = 2; return 1; }
        }
    }
    return 0;
}

/* How a traced path ended (trace's return). */
enum { END_NONE = 0, END_BOUND, END_CLOSED, END_INADMISSIBLE, END_MERGED, END_SELF, END_STEPS, END_FAILED };
static const char *end_name[] = {"none", "the displacement interval's end", "closed loop", "inadmissible states",
                                 "a branch already traced", "its own earlier part", "the 800-step cap", "a failed step"};

/* The continuation options of every path of the map: uz in [0.02, 8] mm,
 * steps 0.02 to 0.5, corrector to 1e-8 (each crossing of the grid is
 * corrected again by Newton to 1e-9), special points located to 1e-5 in
 * arclength, the corner step after 3 cuts, contact changes not reported. */
static mft_cont_opts path_opts(void)
{
    mft_cont_opts o = mft_cont_opts_default();
    o.ds = 0.02; o.ds_max = 0.5; o.lambda_min = 0.02; o.lambda_max = 8.0; o.tol_res = 1e-8;
    o.stop_closed = 1; o.no_contact = 1; o.tol_locate = 1e-5; o.corner_after = 3;
    return o;
}

static int trace(const mft_model *M, const mft_cont_param *par, cmap *c, double uz, const double *x, int nx, int dir)
{
    mft_cont_opts o = path_opts();
    mft_path *P;
    stopper st;
    if (c->np >= MAXB) return END_NONE;
    P = &c->p[c->np];
    st.M = M; st.c = c; st.self = P; st.nx = nx; st.calls = 0; st.merged = 0; st.hits = 0; st.shits = 0;
    if (mft_path_alloc(P, nx, PCAP, M->alloc_ctx) != MFT_OK) return END_NONE;
    o.max_steps = 800; o.direction = dir;
    o.stop = stop_check; o.stop_user = &st;
    mft_continue(M, par, uz, x, &o, P);
    shrink(P);
    c->nfold += P->nfold; c->nbranch += P->nbranch; c->nsolves += P->nsolves;
    add_path(c);
    switch (P->stop) {
    case MFT_STOP_BOUND: return END_BOUND;
    case MFT_STOP_CLOSED: return END_CLOSED;
    case MFT_STOP_USER: return st.merged == 1 ? END_MERGED : st.merged == 2 ? END_SELF : END_INADMISSIBLE;
    case MFT_STOP_STEPS: return END_STEPS;
    default: return END_FAILED;
    }
}

/* Is the end of path Q near a located branch point of the map's own paths
 * (within 0.05 mm in uz and 0.02 N)? */
static int near_branch_point(const cmap *c, const mft_path *Q)
{
    const mft_path_point *e = &Q->pt[Q->count - 1];
    int b, i;
    for (b = 0; b < c->np_map; ++b)
        for (i = 0; i < c->p[b].count; ++i) {
            const mft_path_point *q = &c->p[b].pt[i];
            if (q->kind == MFT_PT_BRANCH && fabs(q->lambda - e->lambda) < 0.05 && fabs(q->reaction - e->reaction) < 0.02) return 1;
        }
    return 0;
}

/* Changes of the number of active contacts between consecutive points of
 * P, and its located branch points. */
static int contact_changes(const mft_path *P)
{
    int i, n = 0;
    for (i = 1; i < P->count; ++i)
        if (P->pt[i].nactive >= 0 && P->pt[i - 1].nactive >= 0 && P->pt[i].nactive != P->pt[i - 1].nactive) ++n;
    return n;
}
static int branch_points(const mft_path *P)
{
    int i, n = 0;
    for (i = 0; i < P->count; ++i) n += P->pt[i].kind == MFT_PT_BRANCH;
    return n;
}

/* --compare: every equilibrium of the former map that no branch crossing
 * matches is accounted for: the branch through it is traced both ways
 * (added to the map as paths np_map..) and the ends of that branch are the
 * reason the map did not reach it; a later one on such a branch is counted
 * as on it. Writes s9_map_missed.csv; prints the counts. */
static void account_missed(const char *dir)
{
    char path[512], msg[160];
    int ic, iu, k, nmiss = 0, non_added = 0, why[8][8], nbp[3] = {0, 0, 0}, ncc = 0, nbb = 0;
    FILE *f;
    memset(why, 0, sizeof why);
    snprintf(path, sizeof path, "%s/s9_map_missed.csv", dir);
    f = fopen(path, "w");
    if (f) fprintf(f, "C,uz,label,stable,reaction,account,end_up,end_down,active_contacts,contact_changes_up,"
                      "contact_changes_down,branch_points_up,branch_points_down\n");
    for (ic = 0; ic < NC; ++ic) {
        mft_config cfg = mft_config_default();
        mft_model M;
        mft_cont_param par;
        int nx;
        mft_law_linear(&cfg.helic_default, 0.9 * Cs[ic]);
        if (mft_model_init(&M, &cfg, msg, sizeof msg) != MFT_OK) return;
        nx = mft_model_nx(&M, MFT_CONTROL_DISP);
        memset(&par, 0, sizeof par);
        par.kind = MFT_PARAM_UZ;
        for (iu = 0; iu < NU; ++iu)
            for (k = 0; k < nfound[ic][iu]; ++k) {
                const eq *e = &found[ic][iu][k];
                int j, in = 0, a, b;
                for (j = 0; j < ncross[ic][iu]; ++j) if (qd(e->x, cross[ic][iu][j].x, M.nq) < 1e-5) in = 1;
                if (in) continue;
                ++nmiss;
                if (maps[ic].np > maps[ic].np_map) {
                    cmap added = maps[ic];
                    int nb;
                    for (nb = 0; nb + maps[ic].np_map < maps[ic].np; ++nb) {
                        added.p[nb] = maps[ic].p[maps[ic].np_map + nb];
                        added.lo[nb] = maps[ic].lo[maps[ic].np_map + nb];
                        added.hi[nb] = maps[ic].hi[maps[ic].np_map + nb];
                    }
                    added.np = maps[ic].np - maps[ic].np_map;
                    if (on_map(&M, &added, grid_uz(iu), e->x, nx, 1)) {
                        ++non_added;
                        if (f) fprintf(f, "%.6g,%.6g,%s,%d,%.9g,on a branch traced for an earlier one,,\n", Cs[ic], grid_uz(iu),
                                       e->label, e->stable, e->force);
                        continue;
                    }
                }
                a = trace(&M, &par, &maps[ic], grid_uz(iu), e->x, nx, 1);
                b = trace(&M, &par, &maps[ic], grid_uz(iu), e->x, nx, -1);
                {
                    /* merged ends at a located branch point of the map: 0, 1 or 2 */
                    const mft_path *up = &maps[ic].p[maps[ic].np - 2], *dn = &maps[ic].p[maps[ic].np - 1];
                    int nb = 0, cu = contact_changes(up), cd = contact_changes(dn), bu = branch_points(up),
                        bd = branch_points(dn);
                    if (a == END_MERGED && near_branch_point(&maps[ic], up)) ++nb;
                    if (b == END_MERGED && near_branch_point(&maps[ic], dn)) ++nb;
                    ++nbp[nb];
                    if (cu > 0 && cd > 0) ++ncc;
                    if (bu == 0 && bd == 0) ++nbb;
                    if (f) fprintf(f, "%.6g,%.6g,%s,%d,%.9g,its branch traced (%d ends at a located branch point),%s,%s,%d,%d,%d,%d,%d\n",
                                   Cs[ic], grid_uz(iu), e->label, e->stable, e->force, nb, end_name[a], end_name[b],
                                   up->count > 0 ? up->pt[0].nactive : -1, cu, cd, bu, bd);
                    if (a > b) { int t = a; a = b; b = t; }
                    ++why[a][b];
                }
            }
    }
    if (f) fclose(f);
    printf("accounting: %d equilibria of the former map are not branch crossings of the map; tracing the branch through "
           "each (both ways), %d lie on a branch traced for an earlier one and the others' branches end at:\n", nmiss,
           non_added);
    {
        int a, b;
        for (a = 0; a < 8; ++a)
            for (b = a; b < 8; ++b)
                if (why[a][b]) printf("  %4d  %s / %s\n", why[a][b], end_name[a], end_name[b]);
    }
    printf("  of these branches, %d / %d / %d have 0 / 1 / 2 ends at a located branch point of the map (within 0.05 mm, "
           "0.02 N); %d locate no branch point of their own; %d change their set of active contacts on the way to both "
           "ends (a junction where a contact opens or closes: no eigenvalue passes through zero, no switch starts)\n",
           nbp[0], nbp[1], nbp[2], nbb, ncc);
}

/* Fold-state seeds: the 2^(N-1) circular combinations solved by plain
 * Newton at uz = 0.02, 2, 4, 6, 8 mm (pass 0; a seed on which it fails is
 * relaxed unloaded first) or at the other displacements of the grid (pass
 * 1, plain Newton only); a seed equilibrium on the map is dropped, any
 * other starts a branch traced both ways. */
static void seed_pass(const mft_model *M, const mft_cont_param *par, cmap *c, int pass)
{
    static const double useed[5] = {0.02, 2.0, 4.0, 6.0, 8.0};
    int nx = mft_model_nx(M, MFT_CONTROL_DISP), ncomb = 1 << (M->N - 1), is, s, j;
    for (is = 0; is < (pass == 0 ? 5 : NU); ++is) {
        double us = pass == 0 ? useed[is] : grid_uz(is);
        if (pass == 1 && (is == 0 || is % 8 == 0)) continue; /* 0.02, 2, 4, 6, 8: pass 0 */
        for (s = 0; s < ncomb; ++s) {
            double x[MFT_STATE_MAX_X + 1], x0[MFT_STATE_MAX_X + 1];
            unsigned long long code = 0;
            memset(x, 0, sizeof x);
            for (j = 0; j + 1 < M->N; ++j)
                if ((s >> j) & 1) code |= 1ULL << (2 * M->N - 2 - mft_fold_bit_circular(M, j));
            mft_sweep_seed(M, code, x);
            x[nx - 1] = 0.0;
            memcpy(x0, x, sizeof x0);
            {
                clock_t t0 = clock();
                int ok = (pass == 0 ? newton_at(M, us, x) : seed_solve(M, par, us, x)) == MFT_OK;
                if (!ok && pass == 0) {
                    memcpy(x, x0, sizeof x0);
                    (void)mft_relax_stable(M, NULL, x, NULL, NULL, NULL, NULL);
                    x[nx - 1] = 0.0;
                    ok = newton_at(M, us, x) == MFT_OK;
                }
                phase[pass == 0 ? PH_SOLVE0 : PH_SOLVE1] += clock() - t0;
                if (!ok) continue;
            }
            if (!admissible(M, x)) continue;
            if (on_map(M, c, us, x, nx, 1)) { ++c->nseed_on; continue; }
            ++c->nseed_new;
            trace(M, par, c, us, x, nx, 1);
            trace(M, par, c, us, x, nx, -1);
        }
    }
}

/* Is branch point i of path b also a located branch point inside another
 * traced path? Then the two branches that cross there are both on the map
 * (b, and the other path through the point both ways), and switching there
 * could only retrace one of them. */
/* |cosine| of the angle between the secants of paths P (around point i)
 * and Q (around j) in (q, uz) */
static double secant_cos(const mft_model *M, const mft_path *P, int i, const mft_path *Q, int j)
{
    double pp = 0.0, qq = 0.0, pq = 0.0, dp, dq;
    int k;
    for (k = 0; k <= M->nq; ++k) {
        dp = k < M->nq ? P->pt[i + 1].x[k] - P->pt[i - 1].x[k] : P->pt[i + 1].lambda - P->pt[i - 1].lambda;
        dq = k < M->nq ? Q->pt[j + 1].x[k] - Q->pt[j - 1].x[k] : Q->pt[j + 1].lambda - Q->pt[j - 1].lambda;
        pp += dp * dp; qq += dq * dq; pq += dp * dq;
    }
    return pp > 0.0 && qq > 0.0 ? fabs(pq) / sqrt(pp * qq) : 1.0;
}

/* a simple branch point: one eigenvalue crosses zero there */
static int bp_simple(const mft_path *P, int i)
{
    return i >= 1 && i + 1 < P->count && P->pt[i - 1].nneg >= 0 && P->pt[i + 1].nneg >= 0 &&
           abs(P->pt[i - 1].nneg - P->pt[i + 1].nneg) == 1;
}

static int bp_traced_both(const mft_model *M, const cmap *c, int b, int i)
{
    const mft_path *P = &c->p[b];
    const mft_path_point *a = &P->pt[i];
    int q, j;
    if (!bp_simple(P, i)) return 0;
    for (q = 0; q < c->np; ++q) {
        const mft_path *Q = &c->p[q];
        if (q == b) continue;
        for (j = 1; j + 1 < Q->count; ++j)
            if (Q->pt[j].kind == MFT_PT_BRANCH && bp_simple(Q, j) && fabs(Q->pt[j].lambda - a->lambda) < BP_TOL &&
                qd(Q->pt[j].x, a->x, M->nq) < BP_TOL && secant_cos(M, P, i, Q, j) < BP_COS) return 1;
    }
    return 0;
}

/* Branch switching at every branch point of the paths from *b on (the
 * switched paths included, while there is room) that is not a branch point
 * of another path too; *b ends past the last. */
static void switch_pass(const mft_model *M, const mft_cont_param *par, cmap *c, int *bp)
{
    int b, i, nx = mft_model_nx(M, MFT_CONTROL_DISP);
    for (b = *bp; b < c->np && c->np < MAXB; ++b) {
        mft_path *P = &c->p[b];
        for (i = 0; i < P->count && c->np < MAXB; ++i) {
            int sg;
            if (P->pt[i].kind != MFT_PT_BRANCH) continue;
            if (bp_traced_both(M, c, b, i)) { ++c->nswitch_skip; continue; }
            for (sg = -1; sg <= 1 && c->np < MAXB; sg += 2) {
                mft_cont_opts o = path_opts();
                mft_path *Q = &c->p[c->np];
                int kk, isnew = 1;
                stopper st;
                st.M = M; st.c = c; st.self = Q; st.nx = nx; st.calls = 0; st.merged = 0; st.hits = 0; st.shits = 0;
                if (mft_path_alloc(Q, nx, PCAP, M->alloc_ctx) != MFT_OK) break;
                ++c->nswitch;
                /* a short unclassified probe first: new unless its first
                 * points beyond the switch lie on a known branch */
                o.max_steps = 8; o.no_stability = 1; o.no_locate = 1;
                if (mft_continue_branch(M, par, P, i, sg, &o, Q) != MFT_OK && Q->count < 3) { mft_path_free(Q); continue; }
                kk = Q->count > 4 ? 4 : Q->count - 1;
                if (kk < 1 || (on_map(M, c, Q->pt[kk].lambda, Q->pt[kk].x, nx, 0) &&
                               on_map(M, c, Q->pt[Q->count - 1].lambda, Q->pt[Q->count - 1].x, nx, 0)))
                    isnew = 0;
                if (!isnew) { mft_path_free(Q); continue; }
                o.max_steps = 800; o.no_stability = 0; o.no_locate = 0;
                o.stop = stop_check; o.stop_user = &st;
                if (mft_continue_branch(M, par, P, i, sg, &o, Q) != MFT_OK && Q->count < 3) { mft_path_free(Q); continue; }
                ++c->nswitch_new;
                shrink(Q);
                c->nfold += Q->nfold; c->nbranch += Q->nbranch; c->nsolves += Q->nsolves;
                add_path(c);
            }
        }
    }
    *bp = b;
}

static double new_map(void)
{
    clock_t t0 = clock();
    char msg[160];
    int ic;
    ex_progress pr;
    ex_progress_begin(&pr, "continuation map (C values)", NC, quiet);
    for (ic = 0; ic < NC; ++ic) {
        mft_config cfg = mft_config_default();
        mft_model M;
        mft_cont_param par;
        cmap *c = &maps[ic];
        int nx, b, i, iu, k;
        clock_t tc;
        mft_law_linear(&cfg.helic_default, 0.9 * Cs[ic]);
        if (mft_model_init(&M, &cfg, msg, sizeof msg) != MFT_OK) { fprintf(stderr, "%s\n", msg); return -1.0; }
        nx = mft_model_nx(&M, MFT_CONTROL_DISP);
        memset(&par, 0, sizeof par);
        par.kind = MFT_PARAM_UZ;
        /* (a) fold-state seeds at a few displacements, (b) branch switching,
         * (c) seeds at the other displacements of the grid, switching on
         * the paths they add */
        {
            clock_t t1 = clock();
            seed_pass(&M, &par, c, 0);
            phase[PH_SEED0] += clock() - t1; t1 = clock();
            b = 0;
            switch_pass(&M, &par, c, &b);
            phase[PH_SWITCH0] += clock() - t1; t1 = clock();
            seed_pass(&M, &par, c, 1);
            phase[PH_SEED1] += clock() - t1; t1 = clock();
            switch_pass(&M, &par, c, &b);
            phase[PH_SWITCH1] += clock() - t1;
        }
        c->np_map = c->np;
        ex_progress_step(&pr, ic + 1);
        /* crossings of the 33 displacements */
        tc = clock();
        for (iu = 0; iu < NU; ++iu) {
            double uz = grid_uz(iu);
            mft_load ld;
            memset(&ld, 0, sizeof ld);
            ld.control = MFT_CONTROL_DISP;
            ld.uz = uz;
            ncross[ic][iu] = 0;
            for (b = 0; b < c->np; ++b) {
                const mft_path *P = &c->p[b];
                for (i = 0; i + 1 < P->count; ++i) {
                    double a = P->pt[i].lambda, bb = P->pt[i + 1].lambda, t, y[MFT_STATE_MAX_X + 1];
                    mft_stability_info si;
                    int dup = 0, bits[64], nbits;
                    if ((a - uz) * (bb - uz) > 0.0 || a == bb) continue;
                    if (i + 2 < P->count && P->pt[i + 1].lambda == uz) continue; /* counted once */
                    t = (uz - a) / (bb - a);
                    for (k = 0; k < nx; ++k) y[k] = P->pt[i].x[k] + t * (P->pt[i + 1].x[k] - P->pt[i].x[k]);
                    if (seg_newton(&M, &P->pt[i], uz, y, nx, 1) != MFT_OK || !admissible(&M, y)) continue;
                    for (k = 0; k < ncross[ic][iu]; ++k) if (qd(cross[ic][iu][k].x, y, M.nq) < 1e-5) dup = 1;
                    if (dup || ncross[ic][iu] >= MAXEQ) continue;
                    if (mft_stability(&M, &ld, y, &si, NULL, NULL) != MFT_OK) continue;
                    {
                        eq *e = &cross[ic][iu][ncross[ic][iu]++];
                        memcpy(e->x, y, sizeof(double) * (size_t)nx);
                        e->stable = si.stable;
                        e->force = -y[nx - 1];
                        nbits = mft_fold_states(&M, y, bits);
                        mft_state_label(bits, nbits, e->label);
                    }
                }
            }
        }
        phase[PH_CROSS] += clock() - tc;
    }
    ex_progress_end(&pr);
    return (double)(clock() - t0) / CLOCKS_PER_SEC;
}

/* inadmissible points of a path (drawn grey) */
static int inadmissible_pt(void *u, const mft_path_point *q) { return !admissible((const mft_model *)u, q->x); }

#define FMIN -0.7
#define FMAX 2.5

/* the picture: one panel per C, reaction force over the prescribed
 * displacement, branches styled by stability, special points marked; the
 * former map's equilibria as dots when compare */
static int draw_map(const char *file, int compare)
{
    msvg g;
    msvg_style st = msvg_solid("#1f5fbf", 1.6), un = msvg_dashed("#d03020", 1.1), gr = msvg_solid("#c8c8c8", 1.0);
    msvg_style old = msvg_mark(MSVG_MARK_DOT, "black", 1.4);
    msvg_style ast = msvg_solid("#2a9d3f", 1.6), aun = msvg_dashed("#2a9d3f", 1.1); /* --compare's added branches */
    char msg[160];
    int ic, b, iu, k;
    if (!msvg_open(&g, file, 1340, 800)) { fprintf(stderr, "s9_map: cannot write %s\n", file); return 0; }
    msvg_title(&g, "S9 displacement-controlled stability map by continuation, b = 0.58 (beta = 60 deg), Table S1 MFT N = 6",
               "equilibrium branches over the prescribed end displacement for five stiffness ratios C = k_helic / 0.9");
    for (ic = 0; ic < NC; ++ic) {
        mft_config cfg = mft_config_default();
        mft_model M;
        msvg_plot P;
        char title[64];
        mft_law_linear(&cfg.helic_default, 0.9 * Cs[ic]);
        if (mft_model_init(&M, &cfg, msg, sizeof msg) != MFT_OK) return 0;
        snprintf(title, sizeof title, "C = %.3g (k_helic = %.3g N/mm^2)", Cs[ic], 0.9 * Cs[ic]);
        msvg_plot_begin(&P, &g, 80 + 410 * (ic % 3), 80 + 350 * (ic / 3), 340, 260, 0.0, 8.0, FMIN, FMAX,
                        "prescribed end displacement u_z [mm]", "axial reaction force [N]", title);
        msvg_zero_lines(&P);
        for (b = 0; b < maps[ic].np; ++b)
            if (!msvg_mft_path(&P, &maps[ic].p[b], 1, b < maps[ic].np_map ? st : ast, b < maps[ic].np_map ? un : aun, gr,
                               inadmissible_pt, &M, 1)) return 0;
        if (compare)
            for (iu = 0; iu < NU; ++iu)
                for (k = 0; k < nfound[ic][iu]; ++k) msvg_point(&P, grid_uz(iu), found[ic][iu][k].force, old);
        msvg_plot_end(&P);
    }
    {
        /* the legend in the free sixth slot */
        msvg_plot L;
        memset(&L, 0, sizeof L);
        L.g = &g; L.px = 80 + 410 * 2; L.py = 80 + 350; L.pw = 340; L.ph = 260;
        L.legend_at = MSVG_LEGEND_TOP_LEFT;
        msvg_legend(&L, st, "stable");
        msvg_legend(&L, un, "unstable");
        msvg_legend(&L, gr, "inadmissible (|phi| &gt; 1 rad or a gap &lt; -1e-3 mm)");
        msvg_mft_path_legend(&L, 0);
        if (compare) {
            msvg_legend(&L, old, "former map (isolated solves + deflation)");
            msvg_legend(&L, ast, "branch through a former-map point off the map");
            msvg_legend(&L, aun, "the same, unstable");
        }
        msvg_plot_end(&L);
    }
    return msvg_close(&g);
}

int main(int argc, char **argv)
{
    const char *dir = "out";
    int compare = 0, a, ic, iu, k, b;
    double tnew, told = -1.0;
    char path[512];
    FILE *f;
    a = ex_check_args(argc, argv, "usage: s9_map [outdir] [--compare] [--quiet]   (outdir: default out)\n",
                      "--compare --quiet");
    if (a >= 0) return a;
    for (a = 1; a < argc; ++a) {
        if (strcmp(argv[a], "--compare") == 0) compare = 1;
        else if (strcmp(argv[a], "--quiet") == 0) quiet = 1;
        else dir = argv[a];
    }
    if (!ex_mkdir_p(dir)) return 1; /* default output directory out/ */
    tnew = new_map();
    if (tnew < 0.0) return 1;
    for (ic = 0; ic < NC; ++ic) {
        cmap *c = &maps[ic];
        int ns = 0, nu = 0;
        for (iu = 0; iu < NU; ++iu)
            for (k = 0; k < ncross[ic][iu]; ++k) { if (cross[ic][iu][k].stable) ++ns; else ++nu; }
        printf("C = %.3f (k_helic = %.3f): %d paths (%d from seeds, %d switched), %d limit and %d branch points; "
               "%d stable and %d unstable equilibria over %d displacements\n", Cs[ic], 0.9 * Cs[ic], c->np, 2 * c->nseed_new,
               c->nswitch_new, c->nfold, c->nbranch, ns, nu, NU);
    }
    printf("continuation map: %.1f s\n", tnew);
#define PHS(k) ((double)phase[k] / CLOCKS_PER_SEC)
    printf("continuation map, CPU by phase: seeds at 5 displacements %.1f s (their Newton solves %.1f s), first switching "
           "pass %.1f s, seeds at the other 28 %.1f s (Newton solves %.1f s), second switching pass %.1f s, crossings of "
           "the grid %.1f s\n", PHS(PH_SEED0), PHS(PH_SOLVE0), PHS(PH_SWITCH0), PHS(PH_SEED1), PHS(PH_SOLVE1), PHS(PH_SWITCH1),
           PHS(PH_CROSS));
#undef PHS
    {
        int np_ = 0, ns_ = 0;
        for (ic = 0; ic < NC; ++ic) { np_ += maps[ic].nswitch; ns_ += maps[ic].nswitch_skip; }
        printf("branch switching: %d probes; %d branch points not probed (located on two traced paths: both branches "
               "through them on the map)\n", np_, ns_);
    }
    /* crossings and branches as CSV */
    snprintf(path, sizeof path, "%s/s9_map.csv", dir);
    f = fopen(path, "w");
    if (!f) { fprintf(stderr, "s9_map: cannot write %s\n", path); return 1; }
    fprintf(f, "C,k_helic,uz,index,label,stable,reaction\n");
    for (ic = 0; ic < NC; ++ic)
        for (iu = 0; iu < NU; ++iu)
            for (k = 0; k < ncross[ic][iu]; ++k)
                fprintf(f, "%.6g,%.6g,%.6g,%d,%s,%d,%.9g\n", Cs[ic], 0.9 * Cs[ic], grid_uz(iu), k, cross[ic][iu][k].label,
                        cross[ic][iu][k].stable, cross[ic][iu][k].force);
    fclose(f);
    snprintf(path, sizeof path, "%s/s9_branches.csv", dir);
    f = fopen(path, "w");
    if (!f) return 1;
    fprintf(f, "C,path,point,uz,reaction,kind,stable,nneg,label\n");
    for (ic = 0; ic < NC; ++ic)
        for (b = 0; b < maps[ic].np; ++b)
            for (k = 0; k < maps[ic].p[b].count; ++k) {
                const mft_path_point *q = &maps[ic].p[b].pt[k];
                fprintf(f, "%.6g,%d,%d,%.8g,%.8g,%d,%d,%d,%s\n", Cs[ic], b, k, q->lambda, q->reaction, q->kind, q->stable, q->nneg, q->label);
            }
    fclose(f);
    if (compare) {
        int tot = 0, hit = 0, miss_st = 0, miss_un = 0, extra = 0;
        told = old_map(dir);
        for (ic = 0; ic < NC; ++ic) {
            int hc = 0, tc = 0;
            for (iu = 0; iu < NU; ++iu) {
                for (k = 0; k < nfound[ic][iu]; ++k) {
                    int j, in = 0;
                    for (j = 0; j < ncross[ic][iu]; ++j) if (qd(found[ic][iu][k].x, cross[ic][iu][j].x, 4 * 6 - 1) < 1e-5) in = 1;
                    ++tot; ++tc;
                    if (in) { ++hit; ++hc; }
                    else if (found[ic][iu][k].stable) ++miss_st;
                    else ++miss_un;
                }
                for (k = 0; k < ncross[ic][iu]; ++k) {
                    int j, in = 0;
                    for (j = 0; j < nfound[ic][iu]; ++j) if (qd(found[ic][iu][j].x, cross[ic][iu][k].x, 4 * 6 - 1) < 1e-5) in = 1;
                    if (!in) ++extra;
                }
            }
            printf("C = %.3f: %d of the former map's %d equilibria lie on the traced branches\n", Cs[ic], hc, tc);
        }
        printf("former map: %d equilibria, %d on the branches, %d not (%d stable, %d unstable); %d branch crossings the former map "
               "did not find; former map %.1f s, continuation %.1f s\n", tot, hit, tot - hit, miss_st, miss_un, extra, told, tnew);
        account_missed(dir);
    }
    snprintf(path, sizeof path, "%s/s9_map.svg", dir);
    if (!draw_map(path, compare)) return 1;
    printf("wrote %s/s9_map.csv, s9_branches.csv and s9_map.svg\n", dir);
    for (ic = 0; ic < NC; ++ic) for (b = 0; b < maps[ic].np; ++b) mft_path_free(&maps[ic].p[b]);
    free(memo_pool);
    return 0;
}
