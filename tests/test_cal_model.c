/* test_cal_model.c - the CFT forward model of the calibration layer under
 * force and displacement control (closed forms), its start states, the MFT
 * comparison model under displacement control (against the core driver), and the
 * robustness of the fit and its reports (non-finite input, bounded MFT
 * increments, JSON on failure and under a decimal-comma locale). */
#include "mft.h"
#include "mft_test.h"
#include <locale.h>

#define PI_ 3.14159265358979323846

static void cft_setup(mft_cft_model *m, int folds)
{
    memset(m, 0, sizeof *m);
    mft_law_table_s1_circ(&m->law); /* k = [0.9, -0.2, 0.6], breakpoints [0.2, 1.3] */
    m->folds = folds;
    m->R = 2.0;
}

/* one fold, rigid machine: the crosshead position is the fold opening, so
 * F = Lc f(x) along the whole law, the negative-stiffness segment included */
static void test_disp_one_fold(void)
{
    mft_cft_model m;
    double x[201], F[201], Lc = 2.0 * PI_ * 2.0, err = 0.0;
    int i, rc, spin = 0;
    cft_setup(&m, 1);
    m.control = 1;
    for (i = 0; i <= 200; ++i) x[i] = 2.0 * i / 200.0;
    rc = mft_cft_simulate(&m, 201, NULL, x, F, NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    for (i = 0; i <= 200; ++i) {
        double e = fabs(F[i] - Lc * mft_law_force(&m.law, x[i]));
        if (e > err) err = e;
        spin += x[i] > 0.2 && x[i] < 1.3;
    }
    EXPECT_NEAR(err, 0.0, 1e-9);
    EXPECT_TRUE(spin > 100); /* the spinodal is traced, not jumped */
}

/* two folds, rigid machine, the crosshead driven 0.01 mm past full fold
 * contact: the contact takes 1000 Lc k1 per fold, F = 1000 Lc k1 x / n
 * (finite, not a failure); back at x = 0.05 both folds open equally on the
 * closed branch, F = Lc k1 x / n */
static void test_disp_contact(void)
{
    mft_cft_model m;
    double x[3] = {0.0, -0.01, 0.05}, F[3], Lc = 2.0 * PI_ * 2.0;
    int rc;
    cft_setup(&m, 2);
    m.control = 1;
    rc = mft_cft_simulate(&m, 3, NULL, x, F, NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    EXPECT_NEAR(F[0], 0.0, 1e-12);
    EXPECT_NEAR(F[1], 1e3 * Lc * 0.9 * -0.01 / 2.0, 1e-9);
    EXPECT_NEAR(F[2], Lc * 0.9 * 0.05 / 2.0, 1e-9);
}

/* one fold with a machine compliance C in series: stable on the spinodal
 * while C < 1/(Lc |k2|), a snap at the peak force when C is larger */
static void test_disp_compliance(void)
{
    mft_cft_model m;
    double x[401], F[401], Lc = 2.0 * PI_ * 2.0, Cc = 1.0 / (Lc * 0.2), err = 0.0, drop = 0.0, Fmax = 0.0;
    int i, rc;
    cft_setup(&m, 1);
    m.control = 1;
    m.effect[MFT_CAL_P_COMPLIANCE] = 0.5 * Cc;
    for (i = 0; i <= 400; ++i) x[i] = 3.0 * i / 400.0;
    rc = mft_cft_simulate(&m, 401, NULL, x, F, NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    for (i = 0; i <= 400; ++i) {
        double w = x[i] - m.effect[MFT_CAL_P_COMPLIANCE] * F[i], e = fabs(F[i] - Lc * mft_law_force(&m.law, w));
        if (e > err) err = e;
        if (i && F[i - 1] - F[i] > drop) drop = F[i - 1] - F[i];
    }
    EXPECT_NEAR(err, 0.0, 1e-9);     /* x = w + C F with F = Lc f(w) everywhere */
    EXPECT_TRUE(drop < 0.05);        /* a smooth descent, no snap */
    m.effect[MFT_CAL_P_COMPLIANCE] = 2.0 * Cc;
    rc = mft_cft_simulate(&m, 401, NULL, x, F, NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    drop = 0.0;
    for (i = 1; i <= 400; ++i) {
        if (F[i] > Fmax) Fmax = F[i];
        if (F[i - 1] - F[i] > drop) drop = F[i - 1] - F[i];
    }
    EXPECT_NEAR(Fmax, Lc * 0.18, 0.02);  /* peak at the first instability */
    EXPECT_TRUE(drop > 0.5);             /* then a snap: the force drops at once */
}

/* three folds, rigid machine: one fold crosses the spinodal while the two
 * others unload on the closed branch; the chain is stable there because
 * 1/(Lc k2) + 2/(Lc k1) < 0, and dF/dx = 1/(1/(Lc k2) + 2/(Lc k1)) */
static void test_disp_sawtooth(void)
{
    mft_cft_model m;
    double x[601], F[601], w[601 * 3], Lc = 2.0 * PI_ * 2.0, slope = 1.0 / (1.0 / (Lc * -0.2) + 2.0 / (Lc * 0.9));
    int i, rc, nspin_max = 0, checked = 0;
    double serr = 0.0;
    cft_setup(&m, 3);
    m.control = 1;
    for (i = 0; i <= 600; ++i) x[i] = 4.5 * i / 600.0;
    rc = mft_cft_simulate(&m, 601, NULL, x, F, w);
    EXPECT_EQ_INT(rc, MFT_OK);
    for (i = 1; i <= 600; ++i) {
        int j, ns = 0, ns0 = 0, nc = 0, nc0 = 0;
        for (j = 0; j < 3; ++j) {
            ns += w[i * 3 + j] > 0.2 + 1e-9 && w[i * 3 + j] < 1.3 - 1e-9;
            ns0 += w[(i - 1) * 3 + j] > 0.2 + 1e-9 && w[(i - 1) * 3 + j] < 1.3 - 1e-9;
            nc += w[i * 3 + j] < 0.2 - 1e-9 && w[i * 3 + j] > 1e-12; /* closed, not in contact */
            nc0 += w[(i - 1) * 3 + j] < 0.2 - 1e-9 && w[(i - 1) * 3 + j] > 1e-12;
        }
        if (ns > nspin_max) nspin_max = ns;
        if (ns == 1 && ns0 == 1 && nc == 2 && nc0 == 2) { /* the first sawtooth, same segments */
            double s = (F[i] - F[i - 1]) / (x[i] - x[i - 1]);
            if (fabs(s - slope) > serr) serr = fabs(s - slope);
            ++checked;
        }
    }
    EXPECT_EQ_INT(nspin_max, 1);
    EXPECT_TRUE(checked > 30);
    EXPECT_NEAR(serr, 0.0, 1e-6);
}

/* creep under displacement control, tau -> infinity (1e12 s against 1 s
 * samples): the creep arm is a spring kv in parallel, q = Lc kv (w - w_0),
 * so each fold follows the tri-linear law with every slope raised by kv.
 * Three folds, rigid machine, the Table S1 law (k2 = -0.2):
 *   kv = 0.1: k2 + kv < 0, the symmetric state is unstable; one fold
 *     crosses the spinodal, the two others unload, the chain held there by
 *     2/(Lc (k1 + kv)) + 1/(Lc (k2 + kv)) < 0, dF/dx the inverse of that sum;
 *   kv = 0.4: k2 + kv > 0, every fold's implicit-step stiffness is
 *     positive, the symmetric state is the stable one: the three folds
 *     cross the spinodal together, w_0 = w_1 = w_2 but for the model's
 *     seed (mft.h MFT__CFT_SEED), which does not grow without relaxation,
 *     dF/dx = Lc (k2 + kv)/3 (CALIBRATION.md section 2, the symmetric
 *     branch under creep). */
static void creep_spring_run(double kv, double *x, double *F, double *w)
{
    mft_cft_model m;
    double t[601];
    int i;
    cft_setup(&m, 3);
    m.control = 1;
    m.effect[MFT_CAL_P_CREEP_K] = kv;
    m.effect[MFT_CAL_P_CREEP_TAU] = 1e12;
    for (i = 0; i <= 600; ++i) { t[i] = i; x[i] = 4.5 * i / 600.0; }
    EXPECT_EQ_INT(mft_cft_simulate(&m, 601, t, x, F, w), MFT_OK);
}

static int on_spinodal(double w) { return w > 0.2 + 1e-9 && w < 1.3 - 1e-9; }

static void test_disp_creep_spring(void)
{
    static double x[601], F[601], w[601 * 3];
    double Lc = 2.0 * PI_ * 2.0, alone = 1.0 / (2.0 / (Lc * 1.0) + 1.0 / (Lc * -0.1)), together = Lc * 0.2 / 3.0;
    double e1 = 0.0, e2 = 0.0, spread = 0.0;
    int i, j, n1 = 0, n3 = 0, nmax = 0;
    creep_spring_run(0.1, x, F, w);
    for (i = 1; i <= 600; ++i) {
        int ns = 0, ns0 = 0, nc = 0;
        for (j = 0; j < 3; ++j) {
            ns += on_spinodal(w[i * 3 + j]);
            ns0 += on_spinodal(w[(i - 1) * 3 + j]);
            nc += w[i * 3 + j] < 0.2 - 1e-9 && w[(i - 1) * 3 + j] < 0.2 - 1e-9;
        }
        if (ns > nmax) nmax = ns;
        if (ns == 1 && ns0 == 1 && nc == 2) {
            e1 = fmax(e1, fabs((F[i] - F[i - 1]) / (x[i] - x[i - 1]) - alone));
            ++n1;
        }
    }
    EXPECT_EQ_INT(nmax, 1);
    EXPECT_TRUE(n1 > 30);
    EXPECT_NEAR(e1, 0.0, 1e-6);
    creep_spring_run(0.4, x, F, w);
    for (i = 1; i <= 600; ++i) {
        int ns = 0;
        for (j = 0; j < 3; ++j) {
            ns += on_spinodal(w[i * 3 + j]) && on_spinodal(w[(i - 1) * 3 + j]);
            spread = fmax(spread, fabs(w[i * 3 + j] - w[i * 3]));
        }
        if (ns == 3) {
            e2 = fmax(e2, fabs((F[i] - F[i - 1]) / (x[i] - x[i - 1]) - together));
            ++n3;
        }
    }
    /* the seed's offset two folds apart on the spinodal, 2e-12 Lc f(l1) /
     * (Lc (k2 + kv)), and no growth (1 % for the rounding of w) */
    EXPECT_TRUE(spread <= 2.0 * 1e-12 * 0.18 / 0.2 * 1.01);
    EXPECT_TRUE(n3 > 100);
    EXPECT_NEAR(e2, 0.0, 1e-6);
}

/* the symmetric crossing under creep is stable at each instant but not in
 * the long run: with a finite tau the creep force relaxes, and a
 * fold-to-fold difference on the spinodal grows. Two folds held on the
 * spinodal (x fixed), their loads differing by D: a weight W and the
 * model's seed (1e-12 Lc f(l1), mft.h MFT__CFT_SEED). With k = k2 on both
 * folds, Lc k2 dw + dq = D for the difference dw = w_0 - w_1, dq = q_0 -
 * q_1, and each implicit step of length h multiplies dw - D/(Lc k2) by
 *   r = (k2 + kv) / (k2 + kv + k2 h / tau)  (> 1 for k2 < 0 < k2 + kv),
 * the implicit-Euler form of the growth rate -k2 / ((k2 + kv) tau); so the
 * difference's increments over a sample (8 steps) grow by r^8 exactly, and
 * the folds part: with W = 1e-6 N, and without a weight from the seed
 * alone (exactly identical folds would stay together for ever), one fold
 * on the open branch (w > l2) and the other back on the closed (w < l1)
 * at the end of the hold. */
static void creep_split_run(double W)
{
    enum { NS = 400 };
    mft_cft_model m;
    static double t[NS], x[NS], F[NS], w[2 * NS], d[NS];
    double tau = 2.0, kv = 0.3, h = 0.1 / 8.0, r = (-0.2 + kv) / (-0.2 + kv - 0.2 * h / tau), err = 0.0;
    int i, ok = 1, checked = 0;
    cft_setup(&m, 2);
    m.control = 1;
    m.gravity_sign = 1.0;
    m.effect[MFT_CAL_P_WEIGHT] = W;
    m.effect[MFT_CAL_P_CREEP_K] = kv;
    m.effect[MFT_CAL_P_CREEP_TAU] = tau;
    for (i = 0; i < NS; ++i) { t[i] = 0.1 * i; x[i] = i < 20 ? 1.5 * i / 19.0 : 1.5; }
    EXPECT_EQ_INT(mft_cft_simulate(&m, NS, t, x, F, w), MFT_OK);
    for (i = 0; i < NS; ++i) d[i] = w[2 * i] - w[2 * i + 1];
    for (i = 22; i < NS; ++i) {
        double i1 = d[i] - d[i - 1], i0 = d[i - 1] - d[i - 2];
        if (!(on_spinodal(w[2 * i]) && on_spinodal(w[2 * i + 1]))) break;
        if (fabs(i0) < 1e-9) continue; /* below: rounding of w (1e-16) counts */
        err = fmax(err, fabs(i1 / i0 / pow(r, 8.0) - 1.0));
        ++checked;
    }
    ok = w[2 * (NS - 1)] > 1.3 && w[2 * (NS - 1) + 1] < 0.2;
    printf("  creep split, W = %g N: %d samples on the growth, max |ratio/r^8 - 1| %.2e, end w = %.4f, %.4f mm\n", W,
           checked, err, w[2 * (NS - 1)], w[2 * (NS - 1) + 1]);
    EXPECT_TRUE(checked > 10);
    EXPECT_NEAR(err, 0.0, 1e-5);
    EXPECT_TRUE(ok);
}

static void test_disp_creep_split(void)
{
    creep_split_run(1e-6);
    creep_split_run(0.0);
}

/* a stepwise crosshead command with a rate effect: where the record holds
 * a level before and after a change, the crosshead steps just after the
 * earlier sample (as the force command does under force control), else it
 * ramps. One fold on its closed branch (k1 = 0.9), damping c = 1 N s/mm, a
 * machine compliance C = 0.05 mm/N, x = 0, 0, 0.2, 0.2 at 1 s: each of the
 * 8 implicit steps h = 1/8 s of the interval after the step solves
 * x = w + C F, F = Lc k1 w + c (w - w_prev)/h, so w - w_eq shrinks by
 *   rho = (C c/h) / (1 + C Lc k1 + C c/h),   w_eq = x / (1 + C Lc k1),
 * per step: w = w_eq (1 - rho^8) at the end of it and w_eq (1 - rho^16) a
 * sample later, F = (x - w)/C. With x = 0, 0, 0.2, 0.3 (no level after the
 * change) the crosshead ramps, and F differs. */
static void test_disp_stepwise(void)
{
    mft_cft_model m;
    double t[4] = {0.0, 1.0, 2.0, 3.0}, x[4] = {0.0, 0.0, 0.2, 0.2}, F[4], w[4], Lc = 2.0 * PI_ * 2.0, C = 0.05, h = 0.125;
    double rho = (C / h) / (1.0 + C * Lc * 0.9 + C / h), weq = 0.2 / (1.0 + C * Lc * 0.9);
    cft_setup(&m, 1);
    m.control = 1;
    m.effect[MFT_CAL_P_DAMPING] = 1.0;
    m.effect[MFT_CAL_P_COMPLIANCE] = C;
    EXPECT_EQ_INT(mft_cft_simulate(&m, 4, t, x, F, w), MFT_OK);
    EXPECT_NEAR(w[2], weq * (1.0 - pow(rho, 8.0)), 1e-12);
    EXPECT_NEAR(w[3], weq * (1.0 - pow(rho, 16.0)), 1e-12);
    EXPECT_NEAR(F[2], (0.2 - w[2]) / C, 1e-9);
    x[3] = 0.3;
    {
        double Fs = F[2];
        EXPECT_EQ_INT(mft_cft_simulate(&m, 4, t, x, F, w), MFT_OK);
        EXPECT_TRUE(fabs(F[2] - Fs) > 1e-2);
    }
}

/* m.stepwise = 1 (the "command: stepwise" key): every sample's level is
 * held over the interval that ends at it, also where the record holds no
 * level before and after a change. Displacement control, as above, x = 0,
 * 0, 0.2, 0.3: the second step relaxes from w[2] towards w_eq3 = 0.3 /
 * (1 + C Lc k1), w[3] = w_eq3 + (w[2] - w_eq3) rho^8. Force control, one
 * fold on its closed branch, c = Lc k1 (relaxation time 1 s), F = 0, 0.5,
 * 0.8 N at 1 s, substeps = 1: the full step and its two halves differ by
 * more than the tolerance, so each interval is four implicit steps h =
 * 1/4 s of (Lc k1 + c/h) w = F + (c/h) w_prev, w - F/(Lc k1) shrinking by
 * r = 1/(1 + Lc k1 h / c) = 0.8 per step: w[1] = w_eq1 (1 - r^4), w[2] =
 * w_eq2 + (w[1] - w_eq2) r^4. Read as a ramp the same records differ; a
 * record that holds its levels (0, 0, 0.5, 0.5) gives the same bits
 * either way. */
static void test_stepwise_flag(void)
{
    mft_cft_model m;
    double t[4] = {0.0, 1.0, 2.0, 3.0}, x[4] = {0.0, 0.0, 0.2, 0.3}, F[4], w[4], Lc = 2.0 * PI_ * 2.0, C = 0.05, h = 0.125;
    double rho = (C / h) / (1.0 + C * Lc * 0.9 + C / h), weq2 = 0.2 / (1.0 + C * Lc * 0.9), weq3 = 0.3 / (1.0 + C * Lc * 0.9);
    double Fc[3] = {0.0, 0.5, 0.8}, u[3], ur[3], r = 0.8, e1 = 0.5 / (Lc * 0.9), e2 = 0.8 / (Lc * 0.9), w1;
    double Fh[4] = {0.0, 0.0, 0.5, 0.5}, uh[4], uh1[4];
    cft_setup(&m, 1);
    m.control = 1;
    m.effect[MFT_CAL_P_DAMPING] = 1.0;
    m.effect[MFT_CAL_P_COMPLIANCE] = C;
    m.stepwise = 1;
    EXPECT_EQ_INT(mft_cft_simulate(&m, 4, t, x, F, w), MFT_OK);
    EXPECT_NEAR(w[2], weq2 * (1.0 - pow(rho, 8.0)), 1e-12);
    EXPECT_NEAR(w[3], weq3 + (w[2] - weq3) * pow(rho, 8.0), 1e-12);
    EXPECT_NEAR(F[3], (0.3 - w[3]) / C, 1e-9);
    cft_setup(&m, 1);
    m.effect[MFT_CAL_P_DAMPING] = Lc * 0.9;
    m.substeps = 1;
    m.stepwise = 1;
    EXPECT_EQ_INT(mft_cft_simulate(&m, 3, t, Fc, u, NULL), MFT_OK);
    w1 = e1 * (1.0 - pow(r, 4.0));
    EXPECT_NEAR(u[1], w1, 1e-12);
    EXPECT_NEAR(u[2], e2 + (w1 - e2) * pow(r, 4.0), 1e-12);
    m.stepwise = 0;
    EXPECT_EQ_INT(mft_cft_simulate(&m, 3, t, Fc, ur, NULL), MFT_OK);
    EXPECT_TRUE(fabs(ur[1] - u[1]) > 1e-3 && fabs(ur[2] - u[2]) > 1e-3);
    EXPECT_EQ_INT(mft_cft_simulate(&m, 4, t, Fh, uh, NULL), MFT_OK);
    m.stepwise = 1;
    EXPECT_EQ_INT(mft_cft_simulate(&m, 4, t, Fh, uh1, NULL), MFT_OK);
    EXPECT_TRUE(memcmp(uh, uh1, sizeof uh) == 0);
    m.stepwise = 2;
    EXPECT_EQ_INT(mft_cft_simulate(&m, 4, t, Fh, uh1, NULL), MFT_ERR_ARG);
}

/* force control from an open start: F = -0.3 N held, u on the open branch
 * w = l2 + (F/Lc - f(l2))/k3 per fold; started closed the folds sit in
 * contact (u = 0) */
static void test_start_open(void)
{
    mft_cft_model m;
    double F[3] = {-0.3, -0.3, -0.3}, u[3], Lc = 2.0 * PI_ * 2.0, w = 1.3 + (-0.3 / Lc + 0.04) / 0.6;
    cft_setup(&m, 3);
    m.start_open = 3;
    EXPECT_EQ_INT(mft_cft_simulate(&m, 3, NULL, F, u, NULL), MFT_OK);
    EXPECT_NEAR(u[2], 3.0 * w, 1e-12);
    m.start_open = 1;
    EXPECT_EQ_INT(mft_cft_simulate(&m, 3, NULL, F, u, NULL), MFT_OK);
    EXPECT_NEAR(u[2], w, 1e-12);
    m.start_open = 0;
    EXPECT_EQ_INT(mft_cft_simulate(&m, 3, NULL, F, u, NULL), MFT_OK);
    EXPECT_NEAR(u[2], 0.0, 1e-15);
    m.start_open = 4;
    EXPECT_EQ_INT(mft_cft_simulate(&m, 3, NULL, F, u, NULL), MFT_ERR_ARG);
}

/* the MFT comparison under displacement control. Data: the core driver
 * (mft_quasistatic, MFT_CONTROL_DISP) pulls a 3-module MFT of the Table S1
 * laws through its sawtooth in 0.01 mm steps; the comparison model, stepped
 * along the same u, gives back the reaction, and the force-controlled model
 * stepped along that reaction gives back u before the first force peak */
enum { MD_STEPS = 260 };
static int mft_disp_history(double *u, double *F)
{
    mft_config c = mft_config_default();
    mft_model M;
    mft_qs_opts o = mft_qs_opts_default();
    mft_history h;
    int k, n = 0;
    c.n_modules = 3;
    c.R = 2.0;
    o.nsteps = MD_STEPS;
    o.load_start.control = o.load_end.control = MFT_CONTROL_DISP;
    o.load_end.uz = 0.01 * MD_STEPS;
    if (mft_model_init(&M, &c, NULL, 0) || mft_history_alloc(&h, &M, MFT_CONTROL_DISP, MD_STEPS + 1)) return 0;
    if (mft_quasistatic(&M, &o, &h, NULL) == MFT_OK)
        for (k = 0; k < h.count; ++k) { u[n] = h.rec[k].load.uz; F[n++] = h.rec[k].end.reaction; }
    mft_history_free(&h);
    return n;
}

static void mft_disp_model(mft_cal_mft_model *m)
{
    memset(m, 0, sizeof *m);
    m->n_modules = 3;
    m->R = 2.0;
    mft_law_table_s1_circ(&m->circ);
    mft_law_table_s1_helic(&m->helic);
}

/* one displacement-controlled MFT file from (u, F): noise sd [N] added to F */
static int mft_disp_file(mft_cal_data *d, const double *u, const double *F, int n, double sd)
{
    size_t cap = 64 * (size_t)n + 256, len;
    char *s = (char *)malloc(cap);
    unsigned long r = 12345UL;
    int i, rc;
    if (!s) return MFT_ERR_NOMEM;
    len = (size_t)snprintf(s, cap, "# structure: mft\n# modules: 3\n# R: 2\n# control: displacement\nt,u,F\n");
    for (i = 0; i < n; ++i) {
        double g = 0.0;
        int k;
        for (k = 0; k < 12; ++k) { r = (r * 1103515245UL + 12345UL) & 0x7fffffffUL; g += (double)r / 2147483648.0; }
        len += (size_t)snprintf(s + len, cap - len, "%d,%.17g,%.17g\n", i, u[i], F[i] + sd * (g - 6.0));
    }
    rc = mft_cal_parse(d, s, len, NULL);
    free(s);
    return rc;
}

static void test_mft_disp(void)
{
    double u[MD_STEPS + 1], F[MD_STEPS + 1], Fm[MD_STEPS + 1], um[MD_STEPS + 1], err = 0.0, uerr = 0.0, drop, rise = -1e300;
    int n = mft_disp_history(u, F), i, peak = -1, valley;
    mft_cal_mft_model m;
    mft_cal_data d;
    mft_cal_report rep;
    TEST_SECTION("MFT comparison under displacement control");
    { /* one fold length: the comparison's MFT (H = 0 -> the development of the tube) has circular
       * folds of the CFT's length Lc = 2 pi R, so a CFT law of radius R is used as calibrated */
        mft_config c;
        mft_model M;
        memset(&c, 0, sizeof c);
        c.n_modules = 3;
        c.R = 2.0;
        EXPECT_EQ_INT(mft_model_init(&M, &c, NULL, 0), MFT_OK);
        EXPECT_NEAR(mft_model_fold_length(&M), 2.0 * PI_ * 2.0, 1e-12);
    }
    EXPECT_EQ_INT(n, MD_STEPS + 1);
    if (n != MD_STEPS + 1) return;
    for (i = 1; i < n && (peak < 0 || F[i] <= F[i - 1]); ++i) if (peak < 0 && F[i] < F[i - 1]) peak = i - 1;
    valley = i - 1;
    drop = F[peak] - F[valley];
    for (i = valley; i < n; ++i) if (F[i] > rise) rise = F[i];
    printf("  core: %d rows to u = %.2f mm, first force peak %.4f N at u = %.2f mm, down to %.4f N at u = %.2f mm\n",
           n, u[n - 1], F[peak], u[peak], F[valley], u[valley]);
    /* the sawtooth: past the first peak a fold sits on its negative-stiffness
     * segment and the force falls while the end is pulled further */
    EXPECT_TRUE(peak > 10 && drop > 1.0 && valley > peak + 10 && rise > F[valley] + 1.0);
    mft_disp_model(&m);
    m.control = 1;
    EXPECT_EQ_INT(mft_cal_mft_simulate(&m, n, u, Fm, NULL, NULL, NULL), MFT_OK);
    for (i = 0; i < n; ++i) if (fabs(Fm[i] - F[i]) > err) err = fabs(Fm[i] - F[i]);
    m.control = 0;
    EXPECT_EQ_INT(mft_cal_mft_simulate(&m, peak + 1, F, um, NULL, NULL, NULL), MFT_OK);
    for (i = 0; i < peak + 1; ++i) if (fabs(um[i] - u[i]) > uerr) uerr = fabs(um[i] - u[i]);
    printf("  comparison model: max |F - F_core| = %.3g N (displacement control), max |u - u_core| = %.3g mm "
           "to the peak (force control)\n", err, uerr);
    EXPECT_NEAR(err, 0.0, 1e-8);
    EXPECT_NEAR(uerr, 0.0, 1e-8);
    /* the loop on noise-free data: residual in F, nothing added */
    EXPECT_EQ_INT(mft_disp_file(&d, u, F, n, 0.0), MFT_OK);
    EXPECT_EQ_INT(mft_cal_run(&d, NULL, &rep), MFT_OK);
    printf("  loop, clean: rms before %.3g %s, after %.3g, %d effects added (%s)\n", rep.rms_before, rep.rms_unit,
           rep.rms_after, rep.n_added, rep.msg);
    EXPECT_TRUE(strcmp(rep.rms_unit, "N") == 0 && rep.control == 1 && rep.is_mft == 1);
    EXPECT_NEAR(rep.rms_before, 0.0, 1e-8);
    EXPECT_EQ_INT(rep.n_added, 0);
    mft_cal_data_free(&d);
    /* with noise: the residual in F reaches the noise */
    EXPECT_EQ_INT(mft_disp_file(&d, u, F, n, 0.01), MFT_OK);
    EXPECT_EQ_INT(mft_cal_run(&d, NULL, &rep), MFT_OK);
    printf("  loop, noise 0.01 N: rms before %.4g %s, after %.4g, noise floor %.4g, %d effects added\n", rep.rms_before,
           rep.rms_unit, rep.rms_after, rep.noise_floor, rep.n_added);
    EXPECT_TRUE(rep.rms_after <= 1.2 * 0.01 && rep.rms_after >= 0.8 * 0.01);
    EXPECT_EQ_INT(rep.n_added, 0);
    mft_cal_data_free(&d);
    /* a compliant machine (0.2 mm/N, stiffer than the spinodal can hold):
     * the descent becomes a snap, a force drop within one step */
    mft_disp_model(&m);
    m.control = 1;
    m.effect[MFT_CAL_P_COMPLIANCE] = 0.2;
    EXPECT_EQ_INT(mft_cal_mft_simulate(&m, n, u, Fm, NULL, NULL, NULL), MFT_OK);
    for (i = 1, drop = 0.0; i < n; ++i) if (Fm[i - 1] - Fm[i] > drop) drop = Fm[i - 1] - Fm[i];
    EXPECT_EQ_INT(mft_disp_file(&d, u, Fm, n, 0.01), MFT_OK);
    EXPECT_EQ_INT(mft_cal_run(&d, NULL, &rep), MFT_OK);
    printf("  compliance 0.2 mm/N: largest drop in one step %.4f N; loop: rms before %.4g %s, after %.4g, "
           "compliance %.4g mm/N, %d effects added (first %d)\n", drop, rep.rms_before, rep.rms_unit, rep.rms_after,
           rep.effect[MFT_CAL_P_COMPLIANCE], rep.n_added, rep.n_added ? rep.effects_added[0] : -1);
    EXPECT_TRUE(drop > 0.5);
    EXPECT_TRUE(rep.n_added >= 1 && rep.effects_added[0] == MFT_CAL_COMPLIANCE);
    EXPECT_TRUE(rep.rms_after <= 1.2 * 0.01);
    EXPECT_NEAR(rep.effect[MFT_CAL_P_COMPLIANCE], 0.2, 0.01);
    mft_cal_data_free(&d);
}

/* the closed tube on its stop under displacement control: below its rest
 * position us the reaction is what the stop carries (any F <= 0 on a rigid
 * machine: the measured one, or 0 without it; (x - us)/C with compliance),
 * and the state comes back unchanged; force control shows the contact
 * regularisation's travel below us instead */
static void test_mft_stop(void)
{
    mft_cal_mft_model m;
    double x[3] = {0.3, -0.2, 0.3}, Fm[3] = {0.0, -1.5, 0.0}, F[3], us, Fc[2] = {0.0, -10.0}, uc[2];
    mft_disp_model(&m);
    EXPECT_EQ_INT(mft_cal_mft_simulate(&m, 2, Fc, uc, NULL, NULL, NULL), MFT_OK);
    us = uc[0];
    printf("  closed tube: rest position %.4g mm, at F = -10 N (force control) %.4g mm\n", us, uc[1]);
    EXPECT_TRUE(us > 0.0 && us < 1e-3 && uc[1] < us && uc[1] > us - 1e-3);
    m.control = 1;
    m.F_meas = Fm;
    EXPECT_EQ_INT(mft_cal_mft_simulate(&m, 3, x, F, NULL, NULL, NULL), MFT_OK);
    EXPECT_NEAR(F[1], -1.5, 0.0);
    EXPECT_NEAR(F[2], F[0], 1e-12);
    EXPECT_TRUE(F[0] > 0.1);
    Fm[1] = 0.4; /* tension measured on the stop: the stop carries none */
    EXPECT_EQ_INT(mft_cal_mft_simulate(&m, 3, x, F, NULL, NULL, NULL), MFT_OK);
    EXPECT_NEAR(F[1], 0.0, 0.0);
    m.F_meas = NULL;
    m.effect[MFT_CAL_P_COMPLIANCE] = 0.2;
    EXPECT_EQ_INT(mft_cal_mft_simulate(&m, 3, x, F, NULL, NULL, NULL), MFT_OK);
    EXPECT_NEAR(F[1], (-0.2 - us) / 0.2, 1e-15);
    EXPECT_NEAR(F[2], F[0], 1e-9);
    m.effect[MFT_CAL_P_COMPLIANCE] = -0.1;
    EXPECT_EQ_INT(mft_cal_mft_simulate(&m, 3, x, F, NULL, NULL, NULL), MFT_ERR_ARG);
}

/* bad input is an error code, never MFT_OK on garbage, never a hang */
static void test_bad_input(void)
{
    mft_cft_model m;
    mft_cal_mft_model mm;
    double F[4] = {0.0, 1.0, 0.0 / 0.0, 1.0}, u[4], F2[2] = {0.0, -66000.0}, F3[2] = {0.0, 1e308};
    cft_setup(&m, 2);
    EXPECT_EQ_INT(mft_cft_simulate(&m, 4, NULL, F, u, NULL), MFT_ERR_NONFINITE);
    EXPECT_EQ_INT(mft_cft_simulate(&m, -1, NULL, F, u, NULL), MFT_ERR_ARG);
    m.effect[MFT_CAL_P_DAMPING] = 1e308 * 10.0;
    F[2] = 0.5;
    EXPECT_EQ_INT(mft_cft_simulate(&m, 4, NULL, F, u, NULL), MFT_ERR_NONFINITE);
    memset(&mm, 0, sizeof mm);
    mm.n_modules = 2;
    EXPECT_EQ_INT(mft_cal_mft_simulate(&mm, 2, F2, u, NULL, NULL, NULL), MFT_ERR_CAPACITY); /* 3.3e6 increments */
    EXPECT_TRUE(mft_cal_mft_simulate(&mm, 2, F3, u, NULL, NULL, NULL) != MFT_OK);
    mm.control = 1; /* a crosshead typo: 10^5 mm in 0.01 mm increments is refused, not run */
    F2[1] = 1e5;
    EXPECT_EQ_INT(mft_cal_mft_simulate(&mm, 2, F2, u, NULL, NULL, NULL), MFT_ERR_CAPACITY);
    mm.effect[MFT_CAL_P_COMPLIANCE] = 0.1;
    EXPECT_EQ_INT(mft_cal_mft_simulate(&mm, 2, F2, u, NULL, NULL, NULL), MFT_ERR_CAPACITY);
    F2[1] = 0.0 / 0.0;
    EXPECT_EQ_INT(mft_cal_mft_simulate(&mm, 2, F2, u, NULL, NULL, NULL), MFT_ERR_NONFINITE);
    mm.control = 2;
    EXPECT_EQ_INT(mft_cal_mft_simulate(&mm, 2, F2, u, NULL, NULL, NULL), MFT_ERR_ARG);
}

/* the loop refuses a non-finite sample with a message naming it, and the
 * JSON report says so; JSON numbers stay "C" under a decimal-comma locale */
static void test_reports(void)
{
    static const char *bad = "# folds: 2\n# R: 2\nt,F,u\n0,0,0\n1,0.5,0.1\n2,1.0,0.2\n3,1.5,0.3\n";
    mft_cal_data d;
    mft_cal_report rep;
    char js[8192];
    int rc;
    EXPECT_EQ_INT(mft_cal_parse(&d, bad, strlen(bad), NULL), MFT_OK);
    d.col[MFT_CAL_COL_F][2] = 1e308; /* what a caller may put in the struct */
    rc = mft_cal_run(&d, NULL, &rep);
    EXPECT_TRUE(rc != MFT_OK);
    EXPECT_TRUE(strstr(rep.msg, "F = ") != NULL && strstr(rep.msg, "row 3") != NULL);
    (void)mft_cal_report_json(&rep, js, sizeof js);
    EXPECT_TRUE(strstr(js, "\"ok\": false") && strstr(js, "\"error\": \"F = "));
    mft_cal_data_free(&d);
    memset(&rep, 0, sizeof rep);
    rep.rms_after = 0.125;
    rep.noise_floor = 1.5;
    snprintf(rep.rms_unit, sizeof rep.rms_unit, "N");
    (void)mft_cal_report_json(&rep, js, sizeof js); /* in the C locale */
    EXPECT_TRUE(strstr(js, "\"rms_unit\": \"N\"") != NULL);
    EXPECT_TRUE(strstr(js, "\"rms_after\": 0.125") != NULL);
    if (setlocale(LC_NUMERIC, "de_DE.UTF-8") || setlocale(LC_NUMERIC, "de_DE.utf8")) {
        char t[16];
        snprintf(t, sizeof t, "%.3f", 0.125);
        (void)mft_cal_report_json(&rep, js, sizeof js);
        EXPECT_TRUE(strchr(t, ',') != NULL); /* the locale is active ... */
        EXPECT_TRUE(strstr(js, "\"rms_after\": 0.125") != NULL && strstr(js, "\"noise_floor\": 1.5") != NULL);
        setlocale(LC_NUMERIC, "C");
    } else printf("  (no de_DE locale here: the decimal-comma JSON check is skipped)\n");
    EXPECT_TRUE(strstr(js, "\"rms_unit\": \"N\"") != NULL);
}

/* One defaults function per option struct: a zeroed struct, NULL and
 * mft_cal_opts_default() resolve to the same values; a bad field is refused
 * by name, by the resolve and by mft_cal_run. */
static int cal_opts_eq(const mft_cal_opts *a, const mft_cal_opts *b)
{
    return a->max_rounds == b->max_rounds && a->screen == b->screen && a->max_iter == b->max_iter &&
           a->min_gain == b->min_gain && a->bootstrap == b->bootstrap && a->seed == b->seed &&
           a->mft_max_dF == b->mft_max_dF;
}

static void test_cal_opts(void)
{
    mft_cal_opts z, r0, r1, r2, bad;
    mft_cal_report rep;
    char msg[MFT_MSG_LEN];
    TEST_SECTION("mft_cal_opts: default, zeroed and NULL resolve alike; bad fields named");
    memset(&z, 0, sizeof z);
    EXPECT_EQ_INT(mft_cal_opts_resolve(&z, &r0, msg), MFT_OK);
    r1 = mft_cal_opts_default();
    EXPECT_EQ_INT(mft_cal_opts_resolve(&r1, &r1, msg), MFT_OK);
    EXPECT_EQ_INT(mft_cal_opts_resolve(NULL, &r2, msg), MFT_OK);
    EXPECT_TRUE(cal_opts_eq(&r0, &r1) && cal_opts_eq(&r0, &r2));
    EXPECT_TRUE(r0.max_rounds == 3 && r0.screen == MFT_CAL_EFFECT_COUNT && r0.max_iter == 20 && r0.bootstrap == 200 &&
                r0.seed == 12345u && r0.min_gain == 0.05);
    bad = mft_cal_opts_default();
    bad.max_iter = -2;
    EXPECT_EQ_INT(mft_cal_opts_resolve(&bad, &r0, msg), MFT_ERR_ARG);
    EXPECT_TRUE(strstr(msg, "max_iter") != NULL);
    bad = mft_cal_opts_default();
    bad.min_gain = 1.5;
    EXPECT_EQ_INT(mft_cal_opts_resolve(&bad, &r0, msg), MFT_ERR_ARG);
    EXPECT_TRUE(strstr(msg, "min_gain") != NULL);
    bad = mft_cal_opts_default();
    bad.max_rounds = MFT_CAL_EFFECT_COUNT + 1;
    EXPECT_EQ_INT(mft_cal_opts_resolve(&bad, &r0, msg), MFT_ERR_ARG);
    EXPECT_TRUE(strstr(msg, "max_rounds") != NULL);
    EXPECT_EQ_INT(mft_cal_opts_resolve(&z, NULL, msg), MFT_ERR_ARG);
    EXPECT_EQ_INT(mft_cal_run(NULL, &bad, &rep), MFT_ERR_ARG);
    EXPECT_TRUE(strstr(rep.msg, "max_rounds") != NULL);
}

int main(void)
{
    test_cal_opts();
    test_disp_one_fold();
    test_disp_compliance();
    test_disp_contact();
    test_disp_sawtooth();
    test_disp_creep_spring();
    test_disp_creep_split();
    test_disp_stepwise();
    test_stepwise_flag();
    test_start_open();
    test_mft_disp();
    test_mft_stop();
    test_bad_input();
    test_reports();
    return mft_test_report();
}
