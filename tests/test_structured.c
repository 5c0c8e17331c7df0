/* test_structured.c - the structured (block-tridiagonal band) path of
 * sections 9-11 against the dense path: Newton steps, Jacobian solves and
 * Jacobian-vector products, bordered solves and whole ramps, under force and
 * displacement control, contact on/off, mixed connectors and handedness,
 * both kinematics, N = 1 .. 96 (docs/MODEL.md "structured solve"). */
#include "mft.h"
#include "tests/mft_test.h"
#include "tests/test_common.h"
#include <stdlib.h>

/* pattern bits: 1 mixed handedness (standard / mirrored in s / mirrored in z),
 * 2 irregular connectors, 4 FREE_ENDS kinematics, 8 D/E contact on */
static int make_model(mft_model *M, int N, int pat)
{
    mft_config c = mft_config_default();
    char msg[256];
    int j, st;
    c.n_modules = N;
    for (j = 0; j < N; ++j) {
        if (pat & 1) c.hand[j] = 1 + (j * 7 / 3) % 3;
        if ((pat & 2) && j + 1 < N) c.connector[j] = (j * 5 / 2) % 2 ? MFT_CON_TPC : MFT_CON_SPC;
    }
    if (pat & 4) c.kinematics = MFT_KIN_FREE_ENDS;
    c.contact_de = (pat & 8) ? MFT_CONTACT_DE_ON : MFT_CONTACT_DE_OFF;
    st = mft_model_init(M, &c, msg, sizeof msg);
    if (st != MFT_OK) printf("  model init failed: %s\n", msg);
    return st;
}

static mft_load make_load(int control, double s)
{
    mft_load L;
    memset(&L, 0, sizeof L);
    L.control = control;
    if (control == MFT_CONTROL_DISP) { L.uz = -0.3 * s; L.Fs = 0.05 * s; }
    else { L.Fz = 0.6 * s; L.Fs = 0.07 * s; L.M = 0.03 * s; }
    return L;
}

static double maxrel(const double *a, const double *b, int n)
{
    double e = 0.0, sc = 0.0;
    int i;
    for (i = 0; i < n; ++i) { e = fmax(e, fabs(a[i] - b[i])); sc = fmax(sc, fmax(fabs(a[i]), fabs(b[i]))); }
    return sc > 0.0 ? e / sc : e;
}

static void random_x(const mft_model *M, mft_test_rng *rng, double *x, int nx)
{
    int i;
    for (i = 0; i < nx; ++i) x[i] = mft_test_uniform(rng, -0.02, 0.02);
    tc_random_q(M, rng, x, 0.3);
}

/* One Newton step from a random point: dense and structured agree */
static void test_steps(void)
{
    static const int Ns[] = {1, 2, 3, 4, 6, 9, 16, 33, 64};
    mft_test_rng rng = {4242};
    int a, pat, ctl, i, fails = 0, runs = 0;
    double worst = 0.0;
    TEST_SECTION("one Newton step: structured vs dense (N = 1..64, 16 patterns, force/disp)");
    for (a = 0; a < (int)(sizeof Ns / sizeof Ns[0]); ++a)
        for (pat = 0; pat < 16; ++pat)
            for (ctl = 0; ctl < 2; ++ctl) {
                mft_model M;
                mft_load L = make_load(ctl, 1.0);
                mft_newton_opts o = mft_newton_opts_default();
                mft_solve_info inf;
                double *x1, *x2;
                int nx, s1, s2;
                if (Ns[a] > 16 && pat % 5 != 0) continue; /* the large ones on a few patterns */
                if (make_model(&M, Ns[a], pat) != MFT_OK) { ++fails; continue; }
                nx = mft_model_nx(&M, ctl);
                x1 = (double *)malloc(sizeof(double) * (size_t)nx);
                x2 = (double *)malloc(sizeof(double) * (size_t)nx);
                random_x(&M, &rng, x1, nx);
                memcpy(x2, x1, sizeof(double) * (size_t)nx);
                o.max_iter = 1; o.no_fallback = 1;
                o.solver = MFT_SOLVER_DENSE_LU; s1 = mft_newton(&M, &L, x1, &o, &inf, NULL);
                o.solver = MFT_SOLVER_STRUCTURED; s2 = mft_newton(&M, &L, x2, &o, &inf, NULL);
                ++runs;
                if (s1 != s2) { ++fails; printf("  N=%d pat=%d ctl=%d: status %d vs %d\n", Ns[a], pat, ctl, s1, s2); }
                else { double e = maxrel(x1, x2, nx); worst = fmax(worst, e); if (!(e < 1e-10)) ++fails; }
                for (i = 0; i < nx; ++i) if (x2[i] != x2[i]) { ++fails; break; }
                free(x1); free(x2);
            }
    printf("  %d steps, worst relative difference %.2e\n", runs, worst);
    EXPECT_EQ_INT(fails, 0);
    EXPECT_TRUE(runs >= 240);
    EXPECT_TRUE(worst < 1e-10);
}

/* J dx = rhs by both paths; the structured answer checked against the dense
 * Jacobian-vector product J dx (mft_residual's J) */
static void test_solves(void)
{
    static const int Ns[] = {1, 2, 5, 8, 13, 40, 96};
    mft_test_rng rng = {777};
    int a, pat, ctl, i, k, fails = 0;
    double worst = 0.0, worst_res = 0.0;
    TEST_SECTION("Jacobian solves and J*dx products: structured vs dense, bordered solve");
    for (a = 0; a < (int)(sizeof Ns / sizeof Ns[0]); ++a)
        for (pat = 0; pat < 16; pat += 3)
            for (ctl = 0; ctl < 2; ++ctl) {
                mft_model M;
                mft_load L = make_load(ctl, 0.7);
                double *x, *rhs, *d1, *d2, *r, *J;
                int nx;
                if (make_model(&M, Ns[a], pat) != MFT_OK) { ++fails; continue; }
                nx = mft_model_nx(&M, ctl);
                x = (double *)malloc(sizeof(double) * (size_t)nx * 5);
                rhs = x + nx; d1 = rhs + nx; d2 = d1 + nx; r = d2 + nx;
                J = (double *)malloc(sizeof(double) * (size_t)nx * (size_t)nx);
                random_x(&M, &rng, x, nx);
                for (i = 0; i < nx; ++i) rhs[i] = mft_test_uniform(&rng, -1, 1);
                if (mft_jacobian_solve(&M, &L, x, MFT_SOLVER_STRUCTURED, rhs, d2) != MFT_OK) { ++fails; goto next; }
                mft_residual(&M, &L, x, r, J);
                {
                    double res = 0.0, nb = 0.0, nj = 0.0;
                    for (i = 0; i < nx; ++i) {
                        double s = -rhs[i];
                        for (k = 0; k < nx; ++k) { s += J[(size_t)i * nx + k] * d2[k]; nj = fmax(nj, fabs(J[(size_t)i * nx + k])); }
                        res = fmax(res, fabs(s)); nb = fmax(nb, fabs(d2[i]));
                    }
                    res /= nj * nb + 1.0;
                    worst_res = fmax(worst_res, res);
                    if (!(res < 1e-12)) ++fails;
                }
                if (Ns[a] <= 64) {
                    double e;
                    if (mft_jacobian_solve(&M, &L, x, MFT_SOLVER_DENSE_LU, rhs, d1) != MFT_OK) { ++fails; goto next; }
                    e = maxrel(d1, d2, nx);
                    worst = fmax(worst, e);
                    if (!(e < 1e-10)) { ++fails; printf("  N=%d pat=%d ctl=%d: rel %.2e\n", Ns[a], pat, ctl, e); }
                }
            next:
                free(x); free(J);
            }
    printf("  worst solve difference %.2e, worst scaled residual |J dx - rhs| %.2e\n", worst, worst_res);
    EXPECT_EQ_INT(fails, 0);
    EXPECT_TRUE(worst < 1e-10);
    EXPECT_TRUE(worst_res < 1e-12);
    /* bordered: [J c; d^T e] [dx; ds] = [rhs; g] against the dense (nx+1) LU */
    {
        mft_model M;
        mft_load L = make_load(MFT_CONTROL_FORCE, 0.5);
        int nx, n1, s, piv[600];
        static double J[600 * 600], B[601 * 601], x[600], r[600], rhs[600], c[600], d[600], dx[600], bb[601];
        double ds = 0.0, e = 0.7, g = -0.4, err = 0.0;
        EXPECT_EQ_INT(make_model(&M, 11, 3), MFT_OK);
        nx = mft_model_nx(&M, MFT_CONTROL_FORCE); n1 = nx + 1;
        random_x(&M, &rng, x, nx);
        for (i = 0; i < nx; ++i) { rhs[i] = mft_test_uniform(&rng, -1, 1); c[i] = mft_test_uniform(&rng, -1, 1); d[i] = mft_test_uniform(&rng, -1, 1); }
        mft_residual(&M, &L, x, r, J);
        for (i = 0; i < nx; ++i) {
            for (k = 0; k < nx; ++k) B[i * n1 + k] = J[i * nx + k];
            B[i * n1 + nx] = c[i]; B[nx * n1 + i] = d[i]; bb[i] = rhs[i];
        }
        B[nx * n1 + nx] = e; bb[nx] = g;
        EXPECT_EQ_INT(mft_lu_solve(n1, B, bb, piv), MFT_OK);
        for (s = MFT_SOLVER_STRUCTURED; s <= MFT_SOLVER_DENSE_LU; ++s) {
            EXPECT_EQ_INT(mft_jacobian_solve_bordered(&M, &L, x, s, rhs, c, d, e, g, dx, &ds), MFT_OK);
            err = fmax(maxrel(dx, bb, nx), fabs(ds - bb[nx]) / fmax(1.0, fabs(bb[nx])));
            printf("  bordered solve (%s) vs dense (nx+1) LU: %.2e\n", s == MFT_SOLVER_STRUCTURED ? "structured" : "dense", err);
            EXPECT_TRUE(err < 1e-10);
        }
        EXPECT_EQ_INT(mft_jacobian_solve_bordered(&M, &L, x, MFT_SOLVER_STRUCTURED, rhs, c, NULL, e, g, dx, &ds), MFT_ERR_ARG);
        EXPECT_EQ_INT(mft_jacobian_solve(&M, &L, x, 99, rhs, dx), MFT_ERR_ARG);
    }
}

/* automatic choice: MFT_SOLVER_LU is bit-identical to the dense LU below
 * MFT_STRUCTURED_MIN_N and to the structured LU from there up */
static void test_auto(void)
{
    mft_test_rng rng = {99};
    int N, i;
    TEST_SECTION("MFT_SOLVER_LU picks the dense LU for small N, the structured LU for large N");
    for (N = 2; N <= 16; N += 2) {
        mft_model M;
        mft_load L = make_load(MFT_CONTROL_FORCE, 1.0);
        mft_newton_opts o = mft_newton_opts_default();
        mft_solve_info inf;
        double x0[16 * 9], xa[16 * 9], xd[16 * 9], xs[16 * 9];
        int nx, same_d = 1, same_s = 1;
        make_model(&M, N, 0);
        nx = mft_model_nx(&M, MFT_CONTROL_FORCE);
        random_x(&M, &rng, x0, nx);
        o.max_iter = 2; o.no_fallback = 1;
        memcpy(xa, x0, sizeof(double) * (size_t)nx); o.solver = MFT_SOLVER_LU; mft_newton(&M, &L, xa, &o, &inf, NULL);
        memcpy(xd, x0, sizeof(double) * (size_t)nx); o.solver = MFT_SOLVER_DENSE_LU; mft_newton(&M, &L, xd, &o, &inf, NULL);
        memcpy(xs, x0, sizeof(double) * (size_t)nx); o.solver = MFT_SOLVER_STRUCTURED; mft_newton(&M, &L, xs, &o, &inf, NULL);
        for (i = 0; i < nx; ++i) { same_d &= xa[i] == xd[i]; same_s &= xa[i] == xs[i]; }
        printf("  N = %2d: LU %s\n", N, same_s && !same_d ? "= structured" : same_d && !same_s ? "= dense" : same_d ? "= both" : "= neither");
        EXPECT_TRUE(N >= 8 ? same_s : same_d);
    }
}

/* whole ramps: force control to a snap region and displacement control, dense
 * vs structured, every record's end outputs */
static void test_ramps(void)
{
    int pat, ctl, N, nrec = 0;
    double worst = 0.0;
    TEST_SECTION("quasi-static ramps: structured vs dense histories (N = 3, 10)");
    for (N = 3; N <= 10; N += 7)
        for (pat = 0; pat < 16; pat += 5)
            for (ctl = 0; ctl < 2; ++ctl) {
                mft_model M;
                mft_history h1, h2;
                mft_qs_opts o;
                int k, s1, s2;
                if (pat == 10) continue; /* irregular connectors with D/E contact: no ramp gets past step 1 */
                make_model(&M, N, pat);
                memset(&o, 0, sizeof o);
                o.nsteps = 12;
                o.load_end.control = o.load_start.control = ctl;
                if (ctl) { o.load_end.uz = 0.4; o.load_end.Fs = 0.02; }
                else { o.load_end.Fz = 0.5; o.load_end.Fs = 0.02; o.load_end.M = 0.01; }
                mft_history_alloc(&h1, &M, ctl, o.nsteps + 1);
                mft_history_alloc(&h2, &M, ctl, o.nsteps + 1);
                o.newton.solver = MFT_SOLVER_DENSE_LU; s1 = mft_quasistatic(&M, &o, &h1, NULL);
                o.newton.solver = MFT_SOLVER_STRUCTURED; s2 = mft_quasistatic(&M, &o, &h2, NULL);
                EXPECT_EQ_INT(s1, MFT_OK);
                EXPECT_EQ_INT(s2, MFT_OK);
                EXPECT_EQ_INT(h1.count, h2.count);
                nrec += h1.count;
                for (k = 0; k < h1.count && k < h2.count; ++k) {
                    double sc = 1.0 + fabs(h1.rec[k].end.uz) + fabs(h1.rec[k].end.us);
                    double e = (fabs(h1.rec[k].end.uz - h2.rec[k].end.uz) + fabs(h1.rec[k].end.us - h2.rec[k].end.us) +
                                fabs(h1.rec[k].end.reaction - h2.rec[k].end.reaction)) / sc;
                    worst = fmax(worst, e);
                    EXPECT_EQ_INT(h1.rec[k].iterations, h2.rec[k].iterations);
                }
                mft_history_free(&h1); mft_history_free(&h2);
            }
    printf("  %d records, worst relative difference of the end outputs %.2e\n", nrec, worst);
    EXPECT_EQ_INT(nrec, 2 * 3 * 2 * 13);
    EXPECT_TRUE(worst < 1e-10);
}

/* workspace sizes: one mft_newton_workspace_size(nx) block serves every
 * model up to nx unknowns on the structured path; above 64 modules a dense
 * solve given such a block allocates its own and still agrees */
static void test_workspace(void)
{
    mft_model M;
    mft_load L = make_load(MFT_CONTROL_FORCE, 1.0);
    mft_newton_opts o = mft_newton_opts_default();
    mft_solve_info inf;
    mft_test_rng rng = {5};
    int nx, nxd, i, ok = 1;
    double *x1, *x2;
    void *ws;
    TEST_SECTION("workspace: one block for smaller models, dense above 64 modules allocates its own");
    for (i = 1; i < 2000; i += 7) {
        int n9 = (i + 2) / 9 * 9 - 2; /* the largest force-control model with at most i unknowns */
        ok &= mft_newton_workspace_size(i + 1) >= mft_newton_workspace_size(i);
        if (n9 >= 7) ok &= mft_newton_workspace_size(i) >= mft_newton_workspace_size_solver(n9, MFT_SOLVER_STRUCTURED);
        if (n9 >= 7 && n9 < 9 * 64) ok &= mft_newton_workspace_size(i) >= mft_newton_workspace_size_solver(n9, MFT_SOLVER_DENSE_LU);
    }
    EXPECT_TRUE(ok);
    EXPECT_EQ_INT(make_model(&M, 70, 2), MFT_OK);
    nx = mft_model_nx(&M, MFT_CONTROL_FORCE);
    nxd = mft_model_nx(&M, MFT_CONTROL_DISP);
    ws = malloc(mft_newton_workspace_size(nxd));
    x1 = (double *)malloc(sizeof(double) * (size_t)nx * 2); x2 = x1 + nx;
    random_x(&M, &rng, x1, nx);
    memcpy(x2, x1, sizeof(double) * (size_t)nx);
    o.max_iter = 1; o.no_fallback = 1;
    o.solver = MFT_SOLVER_DENSE_LU; mft_newton(&M, &L, x1, &o, &inf, ws);
    o.solver = MFT_SOLVER_LU; mft_newton(&M, &L, x2, &o, &inf, ws);
    printf("  N = 70, dense (own workspace) vs auto (structured, caller workspace): %.2e\n", maxrel(x1, x2, nx));
    EXPECT_TRUE(maxrel(x1, x2, nx) < 1e-10);
    /* the smaller model in the same block */
    EXPECT_EQ_INT(make_model(&M, 9, 1), MFT_OK);
    nx = mft_model_nx(&M, MFT_CONTROL_FORCE);
    random_x(&M, &rng, x1, nx);
    o.max_iter = 40; o.no_fallback = 0; o.solver = MFT_SOLVER_LU;
    L = make_load(MFT_CONTROL_FORCE, 0.2);
    EXPECT_EQ_INT(mft_newton(&M, &L, x1, &o, &inf, ws), mft_newton(&M, &L, x1, &o, &inf, NULL));
    free(ws); free(x1);
    /* sweeps: 2N - 1 <= 30 fold bits (N <= 15) are accepted, N = 16 is not */
    {
        static mft_state st[2];
        EXPECT_EQ_INT(make_model(&M, 16, 0), MFT_OK);
        {
            int ns = -1;
            EXPECT_EQ_INT(mft_sweep(&M, NULL, st, 2, &ns, NULL, NULL, NULL), MFT_ERR_CAPACITY);
            EXPECT_EQ_INT(ns, 0); /* 2N-1 = 31 folds: refused before any relaxation */
        }
    }
}

int main(void)
{
    printf("test_structured (mft %s)\n", mft_version());
    test_steps();
    test_solves();
    test_auto();
    test_ramps();
    test_workspace();
    return mft_test_report();
}
