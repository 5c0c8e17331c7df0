/* test_cal_friction.c - Coulomb fold friction in the CFT forward model under
 * displacement control (docs/CALIBRATION.md section 2): closed forms on a
 * linear and on the trilinear fold law (the loading and unloading branches
 * offset by +-Ff, the stick band of 2 Ff at a reversal with no fold
 * motion), agreement with the force-controlled friction model on the same
 * history, the derivative dF/dFf the fit's finite differences take against
 * its closed form, and friction with damping under a hold. */
#include "mft.h"
#include "mft_test.h"

#define PI_ 3.14159265358979323846

static void linear_setup(mft_cft_model *m, double k, double Ff, double C)
{
    memset(m, 0, sizeof *m);
    (void)mft_law_linear(&m->law, k);
    m->folds = 1;
    m->R = 2.0;
    m->control = 1;
    m->effect[MFT_CAL_P_FRICTION] = Ff;
    m->effect[MFT_CAL_P_COMPLIANCE] = C;
}

/* up to X, down to Xd, up to X2 (nup, ndn, nup2 samples per leg) */
static int triangle(double *x, double X, double Xd, double X2, int nup, int ndn, int nup2)
{
    int i, n = 0;
    for (i = 0; i <= nup; ++i) x[n++] = X * i / nup;
    for (i = 1; i <= ndn; ++i) x[n++] = X + (Xd - X) * i / ndn;
    for (i = 1; i <= nup2; ++i) x[n++] = Xd + (X2 - Xd) * i / nup2;
    return n;
}

/* one fold, linear law, rigid machine: F = S k x + Ff while opening, S k x
 * - Ff while closing; at the reversal the force drops by 2 Ff + S k dx
 * between the samples around it */
static void test_linear_rigid(void)
{
    mft_cft_model m;
    double x[200], F[200], w[200], S = 2.0 * PI_ * 2.0, k = 0.5, Ff = 0.3, eup = 0.0, edn = 0.0;
    int i, n, rc;
    TEST_SECTION("one fold, linear law, rigid machine");
    linear_setup(&m, k, Ff, 0.0);
    n = triangle(x, 1.0, 0.4, 1.2, 50, 30, 40);
    rc = mft_cft_simulate(&m, n, NULL, x, F, w);
    EXPECT_EQ_INT(rc, MFT_OK);
    EXPECT_NEAR(F[0], 0.0, 1e-12); /* at rest at x = 0 */
    for (i = 1; i < n; ++i) {
        double s = x[i] > x[i - 1] ? 1.0 : -1.0, e = fabs(F[i] - (S * k * x[i] + s * Ff));
        if (i <= 50 || i > 80) { if (e > eup) eup = e; } else if (e > edn) edn = e;
        EXPECT_NEAR(w[i], x[i], 1e-12);
    }
    EXPECT_NEAR(eup, 0.0, 1e-10);
    EXPECT_NEAR(edn, 0.0, 1e-10);
    EXPECT_NEAR(F[50] - F[51], 2.0 * Ff + S * k * (x[50] - x[51]), 1e-10);
    EXPECT_NEAR(F[81] - F[80], 2.0 * Ff + S * k * (x[81] - x[80]), 1e-10);
}

/* the same fold behind a compliance C: at the reversal the fold sticks
 * while the force falls by 2 Ff along the machine line F = Fpk - (X - x)/C;
 * on the sliding branches S k w = F -+ Ff with x = w + C F */
static void test_linear_stick_band(void)
{
    mft_cft_model m;
    double x[512], F[512], w[512], S = 2.0 * PI_ * 2.0, k = 0.5, Ff = 0.3, C = 0.1, X = 1.0;
    double band = 2.0 * Ff * C, eslide = 0.0, estick = 0.0;
    int i, n, rc, nstick = 0, nslide = 0;
    TEST_SECTION("one fold, linear law, compliance: the stick band");
    linear_setup(&m, k, Ff, C);
    n = triangle(x, X, 0.2, 1.1, 100, 160, 180);
    rc = mft_cft_simulate(&m, n, NULL, x, F, w);
    EXPECT_EQ_INT(rc, MFT_OK);
    for (i = 1; i < n; ++i) {
        int down = i > 100 && i <= 260;
        double s = down ? -1.0 : 1.0;
        if (!down && i <= 100 && x[i] <= C * Ff + 1e-9) { /* held at rest: F = x / C */
            EXPECT_NEAR(w[i], 0.0, 0.0);
            EXPECT_NEAR(F[i], x[i] / C, 1e-12);
        } else if (down && x[i] > X - band - 1e-9) { /* stuck at the peak */
            EXPECT_NEAR(w[i], w[100], 1e-14);
            if (fabs(F[i] - (F[100] - (X - x[i]) / C)) > estick) estick = fabs(F[i] - (F[100] - (X - x[i]) / C));
            ++nstick;
        } else if (down || i <= 100 || x[i] > 0.2 + band + 1e-9) {
            double e = fabs(S * k * w[i] - (F[i] - s * Ff)) + fabs(x[i] - (w[i] + C * F[i]));
            if (e > eslide) eslide = e;
            ++nslide;
        } else EXPECT_NEAR(w[i], w[260], 1e-14); /* stuck at the lower reversal */
    }
    EXPECT_TRUE(nstick >= 10);
    EXPECT_TRUE(nslide >= 300);
    EXPECT_NEAR(estick, 0.0, 1e-10);
    EXPECT_NEAR(eslide, 0.0, 1e-10);
    /* the whole band: the force at its end is 2 Ff below the peak, w unchanged */
    {
        double xe[3] = {0.0, X, X - band}, Fe[3], we[3];
        rc = mft_cft_simulate(&m, 3, NULL, xe, Fe, we);
        EXPECT_EQ_INT(rc, MFT_OK);
        EXPECT_NEAR(Fe[1] - Fe[2], 2.0 * Ff, 1e-10);
        EXPECT_NEAR(we[2], we[1], 1e-14);
        EXPECT_NEAR(Fe[1], (X + Ff / (S * k)) / (1.0 / (S * k) + C), 1e-10);
    }
}

/* one fold, the trilinear law (negative middle slope), rigid machine:
 * F = Lc f(x) + Ff opening along the whole law, the spinodal included,
 * and Lc f(x) - Ff closing back */
static void test_trilinear_rigid(void)
{
    mft_cft_model m;
    double x[400], F[400], Lc = 2.0 * PI_ * 2.0, Ff = 0.05, err = 0.0;
    int i, n, rc, spin = 0;
    TEST_SECTION("one fold, trilinear law, rigid machine: the law shifted by +-Ff");
    memset(&m, 0, sizeof m);
    mft_law_table_s1_circ(&m.law); /* k = [0.9, -0.2, 0.6], breakpoints [0.2, 1.3] */
    m.folds = 1;
    m.R = 2.0;
    m.control = 1;
    m.effect[MFT_CAL_P_FRICTION] = Ff;
    n = triangle(x, 2.0, 0.05, 0.06, 200, 195, 1);
    rc = mft_cft_simulate(&m, n, NULL, x, F, NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    for (i = 1; i < n; ++i) {
        double s = x[i] > x[i - 1] ? 1.0 : -1.0, e = fabs(F[i] - (Lc * mft_law_force(&m.law, x[i]) + s * Ff));
        if (e > err) err = e;
        spin += x[i] > 0.2 && x[i] < 1.3;
    }
    EXPECT_NEAR(err, 0.0, 1e-9);
    EXPECT_TRUE(spin > 200); /* the spinodal traced opening and closing */
}

/* force control and displacement control on one history: three folds
 * under gravity (each fold its own load), friction, a monotone trilinear
 * law and a compliance; the force history with reversals gives u under
 * force control, and that crosshead history gives back the force and the
 * fold openings under displacement control */
static void test_force_consistency(void)
{
    mft_cft_model m;
    double k[3] = {0.9, 0.25, 0.6}, brk[2] = {0.2, 0.9}, Fin[600], u[600], Fdc[600], wf[1800], wd[1800];
    double eF = 0.0, ew = 0.0, legs[6] = {0.0, 6.0, 1.5, 4.5, -0.1, 7.0}, span = 0.0;
    int i, l, n = 0, rc, nleg = 80;
    TEST_SECTION("displacement control gives back the force-controlled history");
    memset(&m, 0, sizeof m);
    (void)mft_law_trilinear(&m.law, k, brk);
    m.folds = 3;
    m.R = 2.0;
    m.gravity_sign = 1.0;
    m.effect[MFT_CAL_P_WEIGHT] = 0.2;
    m.effect[MFT_CAL_P_FRICTION] = 0.25;
    m.effect[MFT_CAL_P_COMPLIANCE] = 0.03;
    m.effect[MFT_CAL_P_REST_OFFSET] = 0.05;
    m.effect[MFT_CAL_P_SENSOR_OFFSET] = 0.01;
    Fin[n++] = 0.0;
    for (l = 0; l + 1 < 6; ++l)
        for (i = 1; i <= nleg; ++i) Fin[n++] = legs[l] + (legs[l + 1] - legs[l]) * i / nleg;
    rc = mft_cft_simulate(&m, n, NULL, Fin, u, wf);
    EXPECT_EQ_INT(rc, MFT_OK);
    m.control = 1;
    rc = mft_cft_simulate(&m, n, NULL, u, Fdc, wd);
    EXPECT_EQ_INT(rc, MFT_OK);
    for (i = 0; i < n; ++i) {
        if (fabs(Fdc[i] - Fin[i]) > eF) eF = fabs(Fdc[i] - Fin[i]);
        for (l = 0; l < 3; ++l) if (fabs(wd[3 * i + l] - wf[3 * i + l]) > ew) ew = fabs(wd[3 * i + l] - wf[3 * i + l]);
        if (wf[3 * i] > span) span = wf[3 * i];
    }
    EXPECT_TRUE(span > 0.9); /* the clamp fold reached the third segment */
    EXPECT_NEAR(eF, 0.0, 1e-9);
    EXPECT_NEAR(ew, 0.0, 1e-9);
}

/* dF/dFf as the fit takes it (finite differences of the forward model)
 * against the closed form of the linear fold behind a compliance: 0 while
 * the fold is held at rest (x < C Ff), +1/(1 + C S k) while opening and in
 * the stick band that follows,
 * -1/(1 + C S k) while closing; with a rigid machine and the trilinear
 * law +-1 at every sample */
static void test_dF_dFf(void)
{
    mft_cft_model m;
    double x[400], Fp[400], Fm[400], S = 2.0 * PI_ * 2.0, k = 0.5, Ff = 0.3, C = 0.1, h = 1e-5, X = 1.0;
    double g = 1.0 / (1.0 + C * S * k), err = 0.0, band = 2.0 * Ff * C;
    int i, n, rc, nchk = 0;
    TEST_SECTION("dF/dFf: finite differences against the closed form");
    linear_setup(&m, k, Ff + h, C);
    n = triangle(x, X, 0.2, 0.2, 100, 160, 1);
    rc = mft_cft_simulate(&m, n, NULL, x, Fp, NULL);
    m.effect[MFT_CAL_P_FRICTION] = Ff - h;
    rc |= mft_cft_simulate(&m, n, NULL, x, Fm, NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    for (i = 1; i <= 260; ++i) {
        double d = (Fp[i] - Fm[i]) / (2.0 * h), want;
        if (fabs(x[i] - (i > 100 ? X - band : C * Ff)) < 1e-3) continue; /* the kinks where a band ends */
        want = i <= 100 ? (x[i] < C * Ff ? 0.0 : g) : x[i] > X - band ? g : -g;
        if (fabs(d - want) > err) err = fabs(d - want);
        ++nchk;
    }
    EXPECT_TRUE(nchk > 250);
    EXPECT_NEAR(err, 0.0, 1e-6);
    memset(&m, 0, sizeof m);
    mft_law_table_s1_circ(&m.law);
    m.folds = 1;
    m.R = 2.0;
    m.control = 1;
    m.effect[MFT_CAL_P_FRICTION] = 0.05 + h;
    n = triangle(x, 2.0, 0.05, 0.06, 200, 195, 1);
    rc = mft_cft_simulate(&m, n, NULL, x, Fp, NULL);
    m.effect[MFT_CAL_P_FRICTION] = 0.05 - h;
    rc |= mft_cft_simulate(&m, n, NULL, x, Fm, NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    err = 0.0;
    for (i = 1; i < n; ++i) {
        double d = (Fp[i] - Fm[i]) / (2.0 * h), want = x[i] > x[i - 1] ? 1.0 : -1.0;
        if (fabs(d - want) > err) err = fabs(d - want);
    }
    EXPECT_NEAR(err, 0.0, 1e-6);
}

/* friction with damping under a hold: the linear fold behind a
 * compliance, driven up at 1 mm/s and held; the damper relaxes and the
 * force settles on the rate-independent opening branch S k w = F - Ff
 * (x = w + C F) at the hold position */
static void test_hold_damping(void)
{
    mft_cft_model m;
    double t[301], x[301], F[301], S = 2.0 * PI_ * 2.0, k = 0.5, Ff = 0.3, C = 0.1, X = 1.0, Fri;
    int i, rc;
    TEST_SECTION("friction and damping under a hold");
    linear_setup(&m, k, Ff, C);
    m.effect[MFT_CAL_P_DAMPING] = 0.5;
    for (i = 0; i <= 300; ++i) {
        t[i] = 0.01 * i;
        x[i] = i <= 100 ? X * i / 100.0 : X;
    }
    rc = mft_cft_simulate(&m, 301, t, x, F, NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    Fri = (X + Ff / (S * k)) / (1.0 / (S * k) + C);
    EXPECT_TRUE(F[100] > Fri + 0.1);  /* the damper carries force while driven */
    EXPECT_NEAR(F[300], Fri, 1e-6);   /* and none once it has relaxed */
    for (i = 101; i <= 300; ++i) EXPECT_TRUE(F[i] <= F[i - 1] + 1e-12); /* relaxation, no rebound */
}

/* two folds under gravity with damping and friction on a rigid machine,
 * driven and held: while held the folds relax against each other and the
 * force relaxes with them, without a jump at any step (with every fold
 * stuck and C = 0 a travel at roundoff must not make the force jump by
 * 2 Ff to set a fold sliding) */
static void test_hold_rigid_two_folds(void)
{
    mft_cft_model m;
    double t[301], x[301], F[301], jump = 0.0;
    int i, rc;
    TEST_SECTION("two folds, damping and friction, rigid machine, held");
    memset(&m, 0, sizeof m);
    mft_law_table_s1_circ(&m.law);
    m.folds = 2;
    m.R = 1.1;
    m.control = 1;
    m.gravity_sign = 1.0;
    m.effect[MFT_CAL_P_WEIGHT] = 0.1;
    m.effect[MFT_CAL_P_DAMPING] = 0.33;
    m.effect[MFT_CAL_P_FRICTION] = 0.25;
    for (i = 0; i <= 300; ++i) {
        t[i] = 0.01 * i;
        x[i] = i <= 60 ? 0.3 * i / 60.0 : 0.3;
    }
    rc = mft_cft_simulate(&m, 301, t, x, F, NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    for (i = 62; i <= 300; ++i) if (fabs(F[i] - F[i - 1]) > jump) jump = fabs(F[i] - F[i - 1]);
    EXPECT_TRUE(jump < 0.05);
    EXPECT_TRUE(F[300] > 0.0 && F[300] < F[60]);
}

/* three identical folds of a softening law behind a rigid machine, the
 * crosshead drawn open (docs/CALIBRATION.md section 2, friction under
 * displacement control). Closed forms, with S = 2 pi R:
 *   A  all three slide open:       F = S k1 x / 3 + Ff,  up to x = 3 l1;
 *   B  one fold leads down its negative slope, the others stick at l1:
 *      F = S (f1 + k2 (x - 3 l1)) + Ff, until F has fallen by 2 Ff, at
 *      x_r = 3 l1 + 2 Ff / (S |k2|), where the stuck folds slide closed;
 *   snap (2 / (S k1) > 1 / (S |k2|)), settled at x_r: the leader slides
 *      open on the open branch, the others closed on the closed one,
 *      S k1 w_c - Ff = S (f2 + k3 (w_L - l2)) + Ff,  w_L + 2 w_c = x_r;
 *   C  on from x_r the closed folds stick (their motion reverses) and the
 *      leader slides: F = F_r + S k3 (x - x_r), until F_r + 2 Ff;
 *   D  all slide open: dF/dx = 1 / (1 / (S k3) + 2 / (S k1)).
 * Without friction's stick the chain would snap at the peak; a snap
 * settled at the next sample's crosshead position instead of x_r would
 * leave the closed folds sliding there, F = S k1 w_c' - Ff. */
static void test_three_folds_snap(void)
{
    mft_cft_model m;
    double k[3] = {0.5, -0.3, 0.5}, brk[2] = {0.3, 0.9}, S = 2.0 * PI_ * 2.0, Ff = 0.2;
    double f1 = k[0] * brk[0], f2 = f1 + k[1] * (brk[1] - brk[0]), xr = 3.0 * brk[0] + 2.0 * Ff / (S * -k[1]);
    double wL = (0.5 * k[0] * xr - 2.0 * Ff / S - f2 + k[2] * brk[1]) / (0.5 * k[0] + k[2]), wc = 0.5 * (xr - wL);
    double Fr = S * k[0] * wc - Ff, xc = xr + 2.0 * Ff / (S * k[2]), kD = 1.0 / (1.0 / (S * k[2]) + 2.0 / (S * k[0]));
    double x[400], F[400], w[1200], eA = 0.0, eB = 0.0, eC = 0.0, eD = 0.0, estick = 0.0, FD0 = 0.0, xD0 = 0.0;
    int i, n = 300, rc, nA = 0, nB = 0, nC = 0, nD = 0;
    TEST_SECTION("three folds, softening law, rigid machine: stick, localised descent, snap settled in place");
    EXPECT_TRUE(wL > brk[1] && wc > 0.0 && wc < brk[0]); /* the closed form's own branch conditions */
    memset(&m, 0, sizeof m);
    EXPECT_EQ_INT(mft_law_trilinear(&m.law, k, brk), MFT_OK);
    m.folds = 3;
    m.R = 2.0;
    m.control = 1;
    m.effect[MFT_CAL_P_FRICTION] = Ff;
    for (i = 0; i < n; ++i) x[i] = 1.4 * i / (n - 1);
    rc = mft_cft_simulate(&m, n, NULL, x, F, w);
    EXPECT_EQ_INT(rc, MFT_OK);
    for (i = 1; i < n; ++i) {
        double e, *wi = w + 3 * i;
        if (x[i] <= 3.0 * brk[0]) {
            e = fabs(F[i] - (S * k[0] * x[i] / 3.0 + Ff)); if (e > eA) eA = e; ++nA;
        } else if (x[i] < xr) {
            e = fabs(F[i] - (S * (f1 + k[1] * (x[i] - 3.0 * brk[0])) + Ff)); if (e > eB) eB = e; ++nB;
            e = fabs(wi[1] - brk[0]) + fabs(wi[2] - brk[0]); if (e > estick) estick = e;
        } else if (x[i] < xc) {
            e = fabs(F[i] - (Fr + S * k[2] * (x[i] - xr))); if (e > eC) eC = e; ++nC;
            e = fabs(wi[1] - wc) + fabs(wi[2] - wc); if (e > estick) estick = e;
        } else if (x[i] > xc + 0.01) {
            if (!nD) { FD0 = F[i]; xD0 = x[i]; }
            else { e = fabs(F[i] - (FD0 + kD * (x[i] - xD0))); if (e > eD) eD = e; }
            ++nD;
        }
    }
    EXPECT_TRUE(nA > 50 && nB > 5 && nC > 5 && nD > 50);
    EXPECT_NEAR(eA, 0.0, 1e-9);
    EXPECT_NEAR(eB, 0.0, 1e-9);  /* one fold alone on k2 (three together: slope S k2 / 3) */
    EXPECT_NEAR(estick, 0.0, 1e-9);
    EXPECT_NEAR(eC, 0.0, 1e-9);  /* the snap settled at x_r, then the leader alone on k3 */
    EXPECT_NEAR(eD, 0.0, 1e-9);
}

/* a deterministic standard normal draw (sum of 12 uniforms - 6) */
static double pseudo_normal(unsigned *s)
{
    double z = -6.0;
    int i;
    for (i = 0; i < 12; ++i) {
        *s = *s * 1664525u + 1013904223u;
        z += (*s >> 8) / 16777216.0;
    }
    return z;
}

/* one linear fold behind a rigid machine, the crosshead record with white
 * sensor noise of SD s: loaded, held, unloaded. A reversal inside the
 * record's noise band is noise (the band 2 s sqrt(2 ln(100 n)), s from
 * the second differences), so the held force stays on the opening line
 * S k x + Ff (to S k times the band) instead of flipping by 2 Ff with the
 * noise's sign; the unloading, a reversal far beyond the band, still
 * drops the force by 2 Ff. */
static void test_noisy_hold(void)
{
    mft_cft_model m;
    double x[700], F[700], S = 2.0 * PI_ * 2.0, k = 0.5, Ff = 0.3, s = 1e-4, X = 1.0, jump = 0.0, band;
    double eup = 0.0, edn = 0.0;
    unsigned seed = 12345u;
    int i, n = 700, rc;
    TEST_SECTION("one fold, rigid machine, noisy crosshead record: a hold does not flip the force by 2 Ff");
    linear_setup(&m, k, Ff, 0.0);
    for (i = 0; i < n; ++i) {
        double c = i <= 100 ? X * i / 100.0 : i <= 500 ? X : X - 0.005 * (i - 500);
        x[i] = c + s * pseudo_normal(&seed);
    }
    band = 2.0 * s * sqrt(2.0 * log(100.0 * n));
    rc = mft_cft_simulate(&m, n, NULL, x, F, NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    for (i = 101; i <= 500; ++i) {
        double e = fabs(F[i] - (S * k * X + Ff));
        if (e > eup) eup = e;
        if (fabs(F[i] - F[i - 1]) > jump) jump = fabs(F[i] - F[i - 1]);
    }
    for (i = 503; i < n; ++i) {
        double e = fabs(F[i] - (S * k * x[i] - Ff));
        if (e > edn) edn = e;
    }
    EXPECT_TRUE(eup < 2.0 * S * k * band);
    EXPECT_TRUE(jump < 0.1 * Ff);
    EXPECT_TRUE(edn < 2.0 * S * k * band); /* closing on S k x - Ff */
    EXPECT_NEAR(F[100] - F[503], 2.0 * Ff + S * k * (x[100] - x[503]), 2.0 * S * k * band);
    /* a staircase command (each level held 3 samples, its steps a large
     * part of the second differences) is a record without noise: the one
     * step back is a reversal, F = S k x - Ff after it */
    for (i = 0; i < 36; ++i) x[i] = i < 33 ? 0.1 * (i / 3) : 0.9;
    rc = mft_cft_simulate(&m, 36, NULL, x, F, NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    EXPECT_NEAR(F[32], S * k * 1.0 + Ff, 1e-12);
    EXPECT_NEAR(F[35], S * k * 0.9 - Ff, 1e-12);
}

int main(void)
{
    test_linear_rigid();
    test_linear_stick_band();
    test_trilinear_rigid();
    test_force_consistency();
    test_dF_dFf();
    test_hold_damping();
    test_hold_rigid_two_folds();
    test_three_folds_snap();
    test_noisy_hold();
    return mft_test_report();
}
