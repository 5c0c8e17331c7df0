/* test_cal_model.c - the CFT forward model of the calibration layer under
 * force and displacement control (closed forms), its start states, and the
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
    EXPECT_TRUE(strstr(rep.message, "F = ") != NULL && strstr(rep.message, "row 3") != NULL);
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

int main(void)
{
    test_disp_one_fold();
    test_disp_compliance();
    test_disp_sawtooth();
    test_start_open();
    test_bad_input();
    test_reports();
    return mft_test_report();
}
