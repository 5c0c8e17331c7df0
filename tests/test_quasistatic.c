/* test_quasistatic.c - the incremental driver (section 13) on Table S1.
 * The snap force and the open-branch gamma are derived here from the law:
 * a connector with uniform elongation w = gamma carries F = f(w) H, so the
 * closed branch ends at F* = f(l1) H = 0.18 * 2 pi R = 2.262 N (H = 2 pi R, the full
 * development, docs/MODEL.md §7), and on the open branch f(gamma) = F/H on the
 * third segment: gamma = l2 + (F/H - f(l2))/k3. The ramp goes to 3 N, past F*
 * (the SI's 1.6 N stays below F* for the full tube). With a non-uniform
 * elongation w(h) the same holds for its mean over the face: every pair end
 * moves with gamma (dw/dgamma = 1), so the connector's axial force is
 * int f(w(h)) dh = H f(mean w) where f is linear (the third segment), and the
 * largest end reaches l1 no later than the mean, at F <= F*. */
#include "mft.h"
#include "tests/mft_test.h"
#include "tests/test_common.h"

/* mean elongation of connector j over its face (strips are linear in h) */
static double mean_elongation(const mft_model *M, const double *x, int j)
{
    double w[4], L[2], s = 0.0;
    int np = mft_connector_elongations(M, x, j, w), p;
    L[0] = np == 1 ? M->H : M->H1;
    L[1] = M->H2;
    for (p = 0; p < np; ++p) s += L[p] * 0.5 * (w[2 * p] + w[2 * p + 1]);
    return s / M->H;
}

static int n_circ_open(const mft_model *M, const double *q)
{
    int bits[2 * MFT_MAX_MODULES], nb = mft_fold_states(M, q, bits), i, n = 0;
    for (i = 1; i < nb; i += 2) n += bits[i]; /* odd positions are circular folds (S11 order) */
    return n;
}

/* open circular folds at SPC (tpc = 0) or TPC (tpc = 1) interfaces */
static int n_circ_open_type(const mft_model *M, const double *q, int tpc)
{
    int bits[2 * MFT_MAX_MODULES], nb = mft_fold_states(M, q, bits), j, n = 0;
    for (j = 0; j + 1 < M->N; ++j)
        if ((M->con[j] == MFT_CON_TPC) == tpc) n += bits[nb - 2 - 2 * j]; /* circular fold of interface j */
    return n;
}

/* form: MFT_CONFORM_EQ15 (Eq. 15 as written: the SPC gap is uniform, its
 * slope tan phi1 of a downstream module whose phi1 stays 0) or the default
 * face gaps (an SPC behind a standard module has element 2's edge over
 * H1..H, and every module turns: no connector stays uniform) */
static void test_force_ramp(int form)
{
    mft_model M;
    mft_qs_opts o;
    mft_history h;
    mft_law c;
    int s, snap = -1, j, eq15 = form == MFT_CONFORM_EQ15;
    double dF = 0.025, Ff = 3.0, Fsnap, w2, gam_open;
    TEST_SECTION(eq15 ? "Table S1 force ramp, Eq. 15 as written: snap force and open-branch gamma from the law"
                      : "Table S1 force ramp, face gaps (default): every fold open by F*, open-branch mean elongation from the law");
    tc_conform = form;
    tc_model(&M, 6, NULL, NULL, 0);
    tc_conform = MFT_CONFORM_DEFAULT;
    mft_law_table_s1_circ(&c);
    Fsnap = mft_law_force(&c, c.brk[0]) * M.H;
    w2 = c.brk[1];
    gam_open = w2 + (Ff / M.H - mft_law_force(&c, w2)) / c.k[2];
    printf("   F* = f(l1) H = %.4f N; open-branch gamma at %.2f N = %.4f mm\n", Fsnap, Ff, gam_open);
    memset(&o, 0, sizeof o);
    o.nsteps = (int)(Ff / dF + 0.5);
    o.load_end.Fz = Ff;
    mft_history_alloc(&h, &M, MFT_CONTROL_FORCE, o.nsteps + 1);
    EXPECT_EQ_INT(mft_quasistatic(&M, &o, &h, NULL), MFT_OK);
    EXPECT_EQ_INT(h.count, o.nsteps + 1);
    /* The SPC connectors stay uniform (their slope is tan phi1 of a module
     * whose phi1 stays 0 under an end force at mid-face), so they snap at the
     * first step past F*. A TPC pair's slope is tan phi_p(n) - tan phi_p(k),
     * nonzero when the neighbours rotate differently: its largest end
     * elongation exceeds the mean F/(k1 H), so it reaches l1 at F <= F*. */
    for (s = 0; s < h.count; ++s)
        if (n_circ_open(&M, h.rec[s].x) == M.N - 1) { snap = s; break; }
    EXPECT_TRUE(snap > 0);
    if (snap > 0) {
        int stpc = -1;
        printf("   all %d circular folds open first at step %d, F = %.3f N (previous step %.3f N: %d open)\n", M.N - 1, snap,
               h.rec[snap].load.Fz, h.rec[snap - 1].load.Fz, n_circ_open(&M, h.rec[snap - 1].x));
        EXPECT_TRUE(h.rec[snap].load.Fz < Fsnap + dF); /* open by the first step past F* */
        if (eq15) {
            EXPECT_TRUE(h.rec[snap].load.Fz >= Fsnap);
            EXPECT_TRUE(h.rec[snap - 1].load.Fz < Fsnap); /* first step past F* */
            EXPECT_EQ_INT(n_circ_open_type(&M, h.rec[snap - 1].x, 0), 0); /* no SPC open before F* */
        }
        for (s = 0; s < h.count; ++s)
            if (n_circ_open_type(&M, h.rec[s].x, 1) == M.N / 2 - (M.N % 2 == 0 ? 1 : 0)) { stpc = s; break; }
        printf("   the %d TPC folds open first at F = %.3f N (<= F* = %.3f N)\n", M.N / 2 - 1, stpc >= 0 ? h.rec[stpc].load.Fz : -1.0, Fsnap);
        EXPECT_TRUE(stpc > 0 && h.rec[stpc].load.Fz <= Fsnap + dF);
        if (stpc > 0 && eq15) EXPECT_EQ_INT(n_circ_open(&M, h.rec[stpc - 1].x), 0);
    }
    for (j = 0; j + 1 < M.N; ++j) {
        double g = h.rec[h.count - 1].x[3 * M.N + j];
        /* the mean elongation is the law's (up to the turn of the connector
         * frames, |theta| < 0.03 rad: measured within 5e-4 under both forms);
         * under Eq. 15 gamma itself is, up to the small helical/SPC rotations,
         * while the face gaps put gamma 2 % off (element ends, not the mean) */
        EXPECT_REL(mean_elongation(&M, h.rec[h.count - 1].x, j), gam_open, 1e-3, 0.0);
        if (eq15) EXPECT_REL(g, gam_open, 2e-3, 0.0);
    }
    printf("   final gammas: ");
    for (j = 0; j + 1 < M.N; ++j) printf("%.5f ", h.rec[h.count - 1].x[3 * M.N + j]);
    printf("; mean elongations: ");
    for (j = 0; j + 1 < M.N; ++j) printf("%.5f ", mean_elongation(&M, h.rec[h.count - 1].x, j));
    printf("\n");
    /* every kept record is an equilibrium */
    {
        double r[200], mx = 0.0;
        int i;
        for (s = 0; s < h.count; ++s) {
            mft_residual(&M, &h.rec[s].load, h.rec[s].x, r, NULL);
            for (i = 0; i < h.nx; ++i) mx = fmax(mx, fabs(r[i]));
        }
        EXPECT_TRUE(mx < 1e-8);
    }
    /* displacement control reproduces the force-controlled curve: at each
     * force-controlled point before the snap, prescribe its uz and compare
     * the reaction with the force */
    {
        mft_model *Mp = &M;
        int nxd = mft_model_nx(Mp, MFT_CONTROL_DISP), k, nchk = 0;
        double x[200], worst = 0.0;
        for (s = 1; s < snap; s += 5) {
            mft_load L;
            mft_solve_info inf;
            memset(&L, 0, sizeof L);
            L.control = MFT_CONTROL_DISP;
            L.uz = h.rec[s].end.uz;
            for (k = 0; k < nxd - 1; ++k) x[k] = h.rec[s].x[k];
            x[nxd - 1] = 0.0; /* start the reaction multiplier from 0 */
            if (mft_newton(Mp, &L, x, NULL, &inf, NULL) != MFT_OK) { EXPECT_TRUE(0); continue; }
            worst = fmax(worst, fabs(-x[nxd - 1] - h.rec[s].load.Fz));
            ++nchk;
        }
        printf("   displacement control at %d points of the force curve: max |reaction - F| = %.2e N\n", nchk, worst);
        EXPECT_TRUE(nchk >= 5);
        EXPECT_NEAR(worst, 0.0, 1e-7);
    }
    /* and the driver itself under displacement control up to the uz of F = 1 N */
    {
        mft_qs_opts od;
        mft_history hd;
        int s40 = (int)(1.0 / dF + 0.5);
        memset(&od, 0, sizeof od);
        od.nsteps = 20;
        od.load_end.control = MFT_CONTROL_DISP;
        od.load_end.uz = h.rec[s40].end.uz;
        mft_history_alloc(&hd, &M, MFT_CONTROL_DISP, od.nsteps + 1);
        EXPECT_EQ_INT(mft_quasistatic(&M, &od, &hd, NULL), MFT_OK);
        EXPECT_EQ_INT(hd.count, od.nsteps + 1);
        EXPECT_NEAR(hd.rec[hd.count - 1].end.reaction, h.rec[s40].load.Fz, 1e-6);
        EXPECT_NEAR(hd.rec[hd.count - 1].end.uz, h.rec[s40].end.uz, 1e-9);
        mft_history_free(&hd);
    }
    mft_history_free(&h);
}

static void test_failure_keeps_history(void)
{
    mft_model M;
    mft_qs_opts o;
    mft_history h;
    int s, i;
    TEST_SECTION("a failed step stops the sweep and keeps the converged records");
    tc_model(&M, 6, NULL, NULL, 0);
    memset(&o, 0, sizeof o);
    o.nsteps = 64;
    o.load_end.Fz = 3.2; /* past the snap at 0.18 H = 2.262 N (step 46 of 64) */
    o.newton.max_iter = 20; /* enough for every smooth step (the first takes 9), not for the snap,
                               which has no nearby root and needs the relaxation fallback */
    o.newton.no_fallback = 1;
    mft_history_alloc(&h, &M, MFT_CONTROL_FORCE, o.nsteps + 1);
    EXPECT_EQ_INT(mft_quasistatic(&M, &o, &h, NULL), MFT_ERR_NOT_CONVERGED);
    EXPECT_EQ_INT(h.status, MFT_ERR_NOT_CONVERGED);
    printf("   failed_step = %d, count = %d\n", h.failed_step, h.count);
    EXPECT_TRUE(h.failed_step > 1);
    /* it fails at the first snap, not before: the last kept record is all
     * closed, and the first opening is at F <= F* = 0.18 H (see above) */
    EXPECT_TRUE(h.failed_step * 3.2 / 64.0 <= 0.18 * M.H + 3.2 / 64.0);
    if (h.count > 0) EXPECT_EQ_INT(n_circ_open(&M, h.rec[h.count - 1].x), 0);
    EXPECT_EQ_INT(h.count, h.failed_step); /* records 0 .. failed_step-1 */
    {
        double r[200], mx = 0.0;
        for (s = 0; s < h.count; ++s) {
            mft_residual(&M, &h.rec[s].load, h.rec[s].x, r, NULL);
            for (i = 0; i < h.nx; ++i) mx = fmax(mx, fabs(r[i]));
            EXPECT_NEAR(h.rec[s].load.Fz, 3.2 * s / 64.0, 1e-12);
        }
        EXPECT_TRUE(mx < 1e-8);
    }
    mft_history_free(&h);
}

static void test_invalid_configs(void)
{
    mft_config c;
    mft_model M;
    char msg[256];
    TEST_SECTION("invalid configurations refused");
#define CHK(field_set, code)                                   \
    do {                                                       \
        c = mft_config_default();                              \
        field_set;                                             \
        EXPECT_EQ_INT(mft_model_init(&M, &c, msg, sizeof msg), code); \
    } while (0)
    CHK((void)0, MFT_OK);
    CHK(c.beta_deg = 90.0, MFT_ERR_GEOMETRY);
    CHK(c.beta_deg = -10.0, MFT_ERR_GEOMETRY);
    CHK(c.beta_deg = 120.0, MFT_ERR_GEOMETRY);
    CHK(c.beta_deg = nan(""), MFT_ERR_NONFINITE);
    CHK(c.beta_deg = 75.0, MFT_ERR_GEOMETRY); /* H2 = 3.6 tan 75 = 13.44 > H = 2 pi R = 12.57 */
    CHK((c.beta_deg = 61.0, c.H_factor = 1.0), MFT_ERR_GEOMETRY); /* H2 = 6.49 > H = pi R = 6.28 */
    CHK((c.beta_deg = 60.0, c.H = 6.0), MFT_ERR_GEOMETRY); /* H2 = 6.235 >= H */
    CHK(c.n_modules = MFT_MAX_MODULES + 1, MFT_ERR_ARG);
    CHK(c.n_modules = -1, MFT_ERR_ARG);
    CHK(c.n_modules = MFT_MAX_MODULES, MFT_OK);
    CHK(c.R = -2.0, MFT_ERR_GEOMETRY);
    CHK(c.l = HUGE_VAL, MFT_ERR_NONFINITE);
    CHK(c.eps = nan(""), MFT_ERR_NONFINITE);
    CHK(c.connector[1] = 7, MFT_ERR_ARG);
    CHK(c.hand[0] = 5, MFT_ERR_ARG);
    CHK(c.contact_de = 9, MFT_ERR_ARG);
    CHK((c.circ_default.nseg = 3, c.circ_default.k[0] = 0.9, c.circ_default.k[1] = -0.2, c.circ_default.k[2] = 0.6,
         c.circ_default.brk[0] = 1.3, c.circ_default.brk[1] = 0.2), MFT_ERR_LAW);
    CHK(c.helic_default.nseg = 9, MFT_ERR_LAW);
    /* zero means default: beta 0 and N = 0 are the Table S1 values (documented) */
    CHK(c.beta_deg = 0.0, MFT_OK);
    EXPECT_NEAR(M.beta, TC_PI / 3.0, 1e-15);
    CHK(c.n_modules = 0, MFT_OK);
    EXPECT_EQ_INT(M.N, 6);
    c = mft_config_default();
    c.beta_deg = 90.0;
    mft_model_init(&M, &c, msg, sizeof msg);
    EXPECT_TRUE(strstr(msg, "beta") != NULL); /* the message names the field */
#undef CHK
}

/* A ramp that cannot converge: in this four-module face-gap tube (literal
 * kinematics, SPC-default-SPC, D/E contact on, eps = 2.1e-4; the case of
 * tests/fuzz/fuzz_drivers.c, rounded) the relaxations creep: the residual,
 * 1e-6 .. 1e-5 N, falls about 1 % per 1000 iterations, so with tol_res =
 * 7.8e-7 (Gauss-Newton, max_iter 100) carrying the reference to the start
 * load fails at every cut and at the floor's snap relaxation (200 x
 * max_iter iterations). The snap's stall test (docs/MODEL.md §16) looks at
 * it once its residual has stayed flat (within 0.5 .. 10 x its best) for 20
 * x max_iter iterations, and every half window after: it stops when, at
 * the rate seen, the creep cannot reach tol_res within the budget (for
 * max_iter 100 at iteration 5407 of the 20000), with MFT_ERR_NOT_CONVERGED
 * and a message saying so. With tol_res = 1e-5 the same ramp runs all its
 * steps (tests/test_relax.c: at 3e-6 the carry creeps there, 9906
 * iterations). */
static int hopeless_ramp(const mft_model *M, int max_iter, double tol_res, mft_history *h)
{
    mft_qs_opts o;
    memset(&o, 0, sizeof o);
    o.nsteps = 12;
    o.load_start.Fz = 0.58;
    o.load_end.Fz = 0.74; o.load_end.M = -0.44;
    o.newton.solver = MFT_SOLVER_GN_CHOLESKY; o.newton.max_iter = max_iter; o.newton.relax = 1;
    o.newton.tol_res = tol_res; o.newton.tol_step = 3.3e-7; o.newton.lm = 2.3e-11;
    mft_history_alloc(h, M, MFT_CONTROL_FORCE, o.nsteps + 1);
    return mft_quasistatic(M, &o, h, NULL);
}
static void test_hopeless_snap(void)
{
    mft_model M;
    mft_history h;
    int mi[2] = {100, 200}, k;
    TEST_SECTION("a snap relaxation that cannot converge stops at its stall test, short of its budget");
    tc_creeping_tube(&M);
    for (k = 0; k < 2; ++k) {
        const char *p;
        int at = -1, need = -1, left = -1;
        EXPECT_EQ_INT(hopeless_ramp(&M, mi[k], 7.8e-7, &h), MFT_ERR_NOT_CONVERGED);
        printf("   max_iter %d: %s\n", mi[k], h.msg);
        EXPECT_EQ_INT(h.status, MFT_ERR_NOT_CONVERGED);
        EXPECT_EQ_INT(h.failed_step, 0);
        EXPECT_EQ_INT(h.count, 0);
        p = strstr(h.msg, "relaxation stalled at iteration ");
        EXPECT_TRUE(p != NULL && strstr(h.msg, "carrying the reference to load_start") == h.msg);
        if (p) EXPECT_EQ_INT(sscanf(p, "relaxation stalled at iteration %d: creeping, %d more needed, %d left", &at, &need, &left), 3);
        /* looked at once a window (20 x max_iter) is flat, stopped far
         * short of the budget: its creep needs more than the rest */
        EXPECT_TRUE(at >= 20 * mi[k] && at < 200 * mi[k] / 2);
        EXPECT_TRUE(need > left && left == 200 * mi[k] - at);
        mft_history_free(&h);
    }
    EXPECT_EQ_INT(hopeless_ramp(&M, 100, 1e-5, &h), MFT_OK);
    EXPECT_EQ_INT(h.count, 13);
    mft_history_free(&h);
}

/* The stall test leaves slow snaps alone: past a limit point the flow
 * passes the ghost of the vanished equilibrium for thousands of iterations
 * with its residual above 10 x its best (docs/MODEL.md §16). The Table S1
 * six-module tube from 2.0 to 2.5 N in 1 mN steps (default Newton budget:
 * window 1200, snap budget 12000) snaps at 2.199 N in 6550 iterations and at
 * 2.205 N in 1636, and runs all 500 steps. */
static void test_slow_snap_kept(void)
{
    mft_model M;
    mft_config c = mft_config_default();
    mft_qs_opts o;
    mft_history h;
    char msg[160];
    int i, nlong = 0, imax = 0;
    TEST_SECTION("snaps longer than the stall test's window are not cut");
    c.n_modules = 6;
    EXPECT_EQ_INT(mft_model_init(&M, &c, msg, sizeof msg), MFT_OK);
    memset(&o, 0, sizeof o);
    o.nsteps = 500;
    o.load_start.Fz = 2.0;
    o.load_end.Fz = 2.5;
    mft_history_alloc(&h, &M, MFT_CONTROL_FORCE, o.nsteps + 1);
    EXPECT_EQ_INT(mft_quasistatic(&M, &o, &h, NULL), MFT_OK);
    EXPECT_EQ_INT(h.count, 501);
    for (i = 0; i < h.count; ++i) {
        if (h.rec[i].relaxed && h.rec[i].iterations > 1200) ++nlong;
        if (h.rec[i].iterations > imax) imax = h.rec[i].iterations;
    }
    printf("   %d records reached by a relaxation of more than 1200 iterations (longest %d)\n", nlong, imax);
    EXPECT_EQ_INT(nlong, 2);
    EXPECT_TRUE(imax > 5 * 1200);
    mft_history_free(&h);
}

int main(void)
{
    printf("test_quasistatic (mft %s)\n", mft_version());
    test_force_ramp(MFT_CONFORM_EQ15);
    test_force_ramp(MFT_CONFORM_DEFAULT);
    test_failure_keeps_history();
    test_invalid_configs();
    test_hopeless_snap();
    test_slow_snap_kept();
    return mft_test_report();
}
