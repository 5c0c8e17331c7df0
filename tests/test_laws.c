/* test_laws.c - fold laws (section 2) and exact strip integrals (section 3).
 *
 * Hand values of f, Psi, f' for linear, trilinear (Table S1) and general
 * piecewise-linear laws; stable phases; invalid laws refused; strip energy
 * against an independent fine quadrature, its gradient and Hessian against
 * central finite differences, at random end elongations in every phase, for
 * wa == wb exactly, and for ends straddling 0, 1 or 2 breakpoints in both
 * orders. Relative error bound: 1e-6 (relative-plus-absolute metric, the
 * absolute floor is 1e-9 of the quantity's natural scale). */
#include "mft.h"
#include "tests/mft_test.h"

static const double RTOL = 1e-6;

/* Independent reference: composite Simpson of Psi(w(x)) (or of the gradient
 * and Hessian integrands) on n panels, pointwise law from the law's own
 * segment formulas checked against hand values above. */
static void quad_strip(const mft_law *law, double L, double wa, double wb, int n, double out[6])
{
    int i, c;
    double h = 1.0 / n;
    for (c = 0; c < 6; ++c) out[c] = 0.0;
    for (i = 0; i <= 2 * n; ++i) {
        double t = 0.5 * h * i, w = wa + t * (wb - wa), s = 1.0 - t;
        double wt = (i == 0 || i == 2 * n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
        double p = mft_law_energy(law, w), f = mft_law_force(law, w), k = mft_law_stiffness(law, w);
        out[0] += wt * p;
        out[1] += wt * f * s;
        out[2] += wt * f * t;
        out[3] += wt * k * s * s;
        out[4] += wt * k * s * t;
        out[5] += wt * k * t * t;
    }
    for (c = 0; c < 6; ++c) out[c] *= L * h / 6.0;
}

static double kmax_of(const mft_law *law)
{
    double m = 0.0;
    int j;
    for (j = 0; j < law->nseg; ++j) if (fabs(law->k[j]) > m) m = fabs(law->k[j]);
    return m;
}

static int n_fail_strip = 0;
static double worst_strip = 0.0;

/* One strip check: energy vs quadrature, g vs FD of E, h vs FD of g, and g,h
 * vs the quadrature of their integrands. */
static void check_strip_x(const mft_law *law, double L, double wa, double wb, const char *tag, int hess_fd)
{
    double g[2], h[3], E, q[6], gp[2], gm[2], d = 1e-6, wsc, km = kmax_of(law), e;
    double fdE[2], fdH[3];
    int before = mft_test_failed_;
    wsc = 1.0 + (fabs(wa) > fabs(wb) ? fabs(wa) : fabs(wb));
    E = mft_strip_energy(law, L, wa, wb, g, h);
    quad_strip(law, L, wa, wb, 4000, q);
    /* FD of E -> g (step d relative to the elongation scale) */
    {
        double s = d * wsc;
        fdE[0] = (mft_strip_energy(law, L, wa + s, wb, NULL, NULL) - mft_strip_energy(law, L, wa - s, wb, NULL, NULL)) / (2 * s);
        fdE[1] = (mft_strip_energy(law, L, wa, wb + s, NULL, NULL) - mft_strip_energy(law, L, wa, wb - s, NULL, NULL)) / (2 * s);
        mft_strip_energy(law, L, wa + s, wb, gp, NULL);
        mft_strip_energy(law, L, wa - s, wb, gm, NULL);
        fdH[0] = (gp[0] - gm[0]) / (2 * s);
        fdH[1] = (gp[1] - gm[1]) / (2 * s);
        mft_strip_energy(law, L, wa, wb + s, gp, NULL);
        mft_strip_energy(law, L, wa, wb - s, gm, NULL);
        fdH[2] = (gp[1] - gm[1]) / (2 * s);
        /* symmetry of the Hessian: d(g0)/dwb must equal h[1] as well */
        e = (gp[0] - gm[0]) / (2 * s);
        if (hess_fd) EXPECT_REL(e, h[1], RTOL, 1e-9 * L * km);
    }
    EXPECT_REL(E, q[0], RTOL, 1e-9 * L * km * wsc * wsc);
    EXPECT_REL(g[0], fdE[0], RTOL, 1e-9 * L * km * wsc);
    EXPECT_REL(g[1], fdE[1], RTOL, 1e-9 * L * km * wsc);
    EXPECT_REL(g[0], q[1], RTOL, 1e-9 * L * km * wsc);
    EXPECT_REL(g[1], q[2], RTOL, 1e-9 * L * km * wsc);
    if (hess_fd) {
        EXPECT_REL(h[0], fdH[0], RTOL, 1e-9 * L * km);
        EXPECT_REL(h[1], fdH[1], RTOL, 1e-9 * L * km);
        EXPECT_REL(h[2], fdH[2], RTOL, 1e-9 * L * km);
    }
    /* the Hessian integrand jumps at a breakpoint: the Simpson reference has an
     * O(h^2) error there, hence a looser (still 1e-6) comparison only vs FD */
    if (hess_fd) {
        double rel = 0.0, sc;
        int c;
        for (c = 0; c < 3; ++c) {
            double a = c == 0 ? h[0] : (c == 1 ? h[1] : h[2]), b = fdH[c];
            sc = fabs(a) > fabs(b) ? fabs(a) : fabs(b);
            sc = sc > 1e-9 * L * km ? sc : 1e-9 * L * km;
            if (fabs(a - b) / sc > rel) rel = fabs(a - b) / sc;
        }
        if (rel > worst_strip) worst_strip = rel;
    }
    if (mft_test_failed_ > before) {
        ++n_fail_strip;
        printf("    (strip case %s: L=%g wa=%.9g wb=%.9g)\n", tag, L, wa, wb);
    }
}

static void check_strip(const mft_law *law, double L, double wa, double wb, const char *tag)
{
    check_strip_x(law, L, wa, wb, tag, 1);
}

/* Exact Hessian of a strip crossing one breakpoint b from slope k1 to k2 at
 * t_b = (b - wa)/(wb - wa), by hand: int (1-t)^2, int t(1-t), int t^2 split at t_b. */
static void hand_hess_one_break(double L, double k1, double k2, double tb, double h[3])
{
    double s0 = 1.0 - tb;
    double I00 = (1.0 - s0 * s0 * s0) / 3.0;          /* int_0^tb (1-t)^2 */
    double I01 = tb * tb / 2.0 - tb * tb * tb / 3.0;  /* int_0^tb t(1-t)  */
    double I11 = tb * tb * tb / 3.0;                  /* int_0^tb t^2     */
    h[0] = L * (k1 * I00 + k2 * (1.0 / 3.0 - I00));
    h[1] = L * (k1 * I01 + k2 * (1.0 / 6.0 - I01));
    h[2] = L * (k1 * I11 + k2 * (1.0 / 3.0 - I11));
}

static void test_hand_values(void)
{
    mft_law lin, tri, gen;
    double kg[4] = {2.0, -1.0, 0.5, 1.0}, bg[3] = {0.5, 1.0, 2.0};
    TEST_SECTION("hand values of f, Psi, f'");
    EXPECT_EQ_INT(mft_law_linear(&lin, 1.3), MFT_OK);
    EXPECT_NEAR(mft_law_force(&lin, 0.5), 0.65, 1e-15);
    EXPECT_NEAR(mft_law_energy(&lin, 0.5), 0.1625, 1e-15);
    EXPECT_NEAR(mft_law_stiffness(&lin, 0.5), 1.3, 0.0);
    EXPECT_NEAR(mft_law_force(&lin, -0.2), -0.26, 1e-15);
    EXPECT_NEAR(mft_law_energy(&lin, -0.2), 0.026, 1e-15);

    mft_law_table_s1_circ(&tri);
    EXPECT_EQ_INT(tri.nseg, 3);
    /* f: 0.9 w up to 0.2, then 0.18 - 0.2 (w - 0.2), then -0.04 + 0.6 (w - 1.3) */
    EXPECT_NEAR(mft_law_force(&tri, 0.1), 0.09, 1e-15);
    EXPECT_NEAR(mft_law_force(&tri, 0.2), 0.18, 1e-15);
    EXPECT_NEAR(mft_law_force(&tri, 0.5), 0.12, 1e-15);
    EXPECT_NEAR(mft_law_force(&tri, 1.3), -0.04, 1e-15);
    EXPECT_NEAR(mft_law_force(&tri, 2.0), 0.38, 1e-15);
    EXPECT_NEAR(mft_law_force(&tri, -0.1), -0.09, 1e-15); /* w < 0 continues slope k1 */
    /* Psi: 0.45 w^2; 0.018 + 0.18 d - 0.1 d^2; 0.095 - 0.04 d + 0.3 d^2 */
    EXPECT_NEAR(mft_law_energy(&tri, 0.1), 0.0045, 1e-15);
    EXPECT_NEAR(mft_law_energy(&tri, 0.2), 0.018, 1e-15);
    EXPECT_NEAR(mft_law_energy(&tri, 0.5), 0.018 + 0.18 * 0.3 - 0.1 * 0.09, 1e-15);
    EXPECT_NEAR(mft_law_energy(&tri, 1.3), 0.095, 1e-15);
    EXPECT_NEAR(mft_law_energy(&tri, 2.0), 0.214, 1e-15);
    EXPECT_NEAR(mft_law_energy(&tri, -0.1), 0.0045, 1e-15);
    EXPECT_NEAR(mft_law_stiffness(&tri, 0.1), 0.9, 0.0);
    EXPECT_NEAR(mft_law_stiffness(&tri, 0.7), -0.2, 0.0);
    EXPECT_NEAR(mft_law_stiffness(&tri, 1.9), 0.6, 0.0);
    EXPECT_EQ_INT(mft_law_segment(&tri, 0.19), 0);
    EXPECT_EQ_INT(mft_law_segment(&tri, 0.2), 1);
    EXPECT_EQ_INT(mft_law_segment(&tri, 1.3), 2);
    EXPECT_EQ_INT(mft_law_phase(&tri, 0.1), 0);
    EXPECT_EQ_INT(mft_law_phase(&tri, 0.7), 1);
    EXPECT_EQ_INT(mft_law_phase(&tri, 1.5), 2);
    EXPECT_EQ_INT(mft_law_phase(&lin, 5.0), 0);

    /* general 4-segment law: f(0.5)=1, f(1)=0.5, f(2)=1, f(3)=2;
     * Psi(0.5)=0.25, Psi(1)=0.625, Psi(2)=1.375, Psi(3)=2.875, Psi(0.75)=0.46875 */
    EXPECT_EQ_INT(mft_law_init(&gen, 4, kg, bg), MFT_OK);
    EXPECT_NEAR(mft_law_force(&gen, 0.5), 1.0, 1e-15);
    EXPECT_NEAR(mft_law_force(&gen, 1.0), 0.5, 1e-15);
    EXPECT_NEAR(mft_law_force(&gen, 2.0), 1.0, 1e-15);
    EXPECT_NEAR(mft_law_force(&gen, 3.0), 2.0, 1e-15);
    EXPECT_NEAR(mft_law_energy(&gen, 0.5), 0.25, 1e-15);
    EXPECT_NEAR(mft_law_energy(&gen, 0.75), 0.46875, 1e-15);
    EXPECT_NEAR(mft_law_energy(&gen, 1.0), 0.625, 1e-15);
    EXPECT_NEAR(mft_law_energy(&gen, 2.0), 1.375, 1e-15);
    EXPECT_NEAR(mft_law_energy(&gen, 3.0), 2.875, 1e-14);
    EXPECT_NEAR(mft_law_stiffness(&gen, 1.5), 0.5, 0.0);
    /* Psi' = f by central differences away from breakpoints */
    {
        double ws[5] = {0.3, 0.8, 1.4, 2.7, -0.4};
        int i;
        for (i = 0; i < 5; ++i) {
            double h = 1e-6, w = ws[i];
            EXPECT_NEAR((mft_law_energy(&gen, w + h) - mft_law_energy(&gen, w - h)) / (2 * h), mft_law_force(&gen, w), 1e-8);
            EXPECT_NEAR((mft_law_force(&gen, w + h) - mft_law_force(&gen, w - h)) / (2 * h), mft_law_stiffness(&gen, w), 1e-8);
        }
    }
}

static void test_stable_phases(void)
{
    mft_law tri, lin, gen, g3;
    double w[8];
    double k3[5] = {1.0, -1.0, 2.0, -1.0, 1.0}, b3[4] = {1.0, 2.5, 3.0, 5.0};
    double kg[4] = {2.0, -1.0, 0.5, 1.0}, bg[3] = {0.5, 1.0, 2.0};
    int n;
    TEST_SECTION("stable phases");
    mft_law_table_s1_circ(&tri);
    n = mft_law_stable_phases(&tri, w, 8);
    EXPECT_EQ_INT(n, 2);
    EXPECT_NEAR(w[0], 0.0, 0.0);
    /* w* = l2 - f(l2)/k3 = 1.3 + 0.04/0.6 */
    EXPECT_NEAR(w[1], 1.3 + 0.04 / 0.6, 1e-14);
    EXPECT_NEAR(w[1], 1.36667, 1e-5);
    EXPECT_NEAR(mft_law_force(&tri, w[1]), 0.0, 1e-15);
    EXPECT_EQ_INT(mft_law_check_bistable(&tri), MFT_OK);
    mft_law_table_s1_helic(&lin);
    EXPECT_EQ_INT(mft_law_stable_phases(&lin, w, 8), 1);
    EXPECT_EQ_INT(mft_law_check_bistable(&lin), MFT_ERR_LAW_UNSTABLE);
    /* a law whose f never returns to zero: monostable */
    mft_law_init(&gen, 4, kg, bg);
    EXPECT_EQ_INT(mft_law_stable_phases(&gen, w, 8), 1);
    EXPECT_EQ_INT(mft_law_check_bistable(&gen), MFT_ERR_LAW_UNSTABLE);
    /* tristable: f(1)=1, f(2.5)=-0.5, f(3)=0.5, f(5)=-1.5 => zeros 2.75, 6.5 */
    mft_law_init(&g3, 5, k3, b3);
    n = mft_law_stable_phases(&g3, w, 8);
    EXPECT_EQ_INT(n, 3);
    if (n == 3) {
        EXPECT_NEAR(w[0], 0.0, 0.0);
        EXPECT_NEAR(w[1], 2.75, 1e-14);
        EXPECT_NEAR(w[2], 6.5, 1e-14);
    }
    /* max limits the values written but not the count */
    w[1] = -7.0;
    EXPECT_EQ_INT(mft_law_stable_phases(&g3, w, 1), 3);
    EXPECT_NEAR(w[1], -7.0, 0.0);
}

static void test_invalid_laws(void)
{
    mft_law L;
    double k[9] = {1, -1, 1, 1, 1, 1, 1, 1, 1}, b[8] = {1, 2, 3, 4, 5, 6, 7, 8};
    double bu[2] = {1.3, 0.2}, bn[2] = {-0.2, 1.3}, bz[2] = {0.0, 1.3}, beq[2] = {0.5, 0.5};
    double knan[3] = {0.9, 0.0, 0.6}, bnan[2] = {0.2, 0.0};
    mft_config cfg;
    mft_model M;
    char msg[200];
    TEST_SECTION("invalid laws refused");
    knan[1] = nan("");
    bnan[1] = nan("");
    EXPECT_EQ_INT(mft_law_init(&L, 3, k, bu), MFT_ERR_LAW);
    EXPECT_EQ_INT(mft_law_init(&L, 3, k, bn), MFT_ERR_LAW);
    EXPECT_EQ_INT(mft_law_init(&L, 3, k, bz), MFT_ERR_LAW);
    EXPECT_EQ_INT(mft_law_init(&L, 3, k, beq), MFT_ERR_LAW);
    EXPECT_EQ_INT(mft_law_init(&L, 3, knan, b), MFT_ERR_LAW);
    EXPECT_EQ_INT(mft_law_init(&L, 3, k, bnan), MFT_ERR_LAW);
    EXPECT_EQ_INT(mft_law_linear(&L, HUGE_VAL), MFT_ERR_LAW);
    EXPECT_EQ_INT(mft_law_init(&L, 0, k, b), MFT_ERR_LAW);
    EXPECT_EQ_INT(mft_law_init(&L, 9, k, b), MFT_ERR_LAW);
    EXPECT_EQ_INT(mft_law_init(&L, 8, k, b), MFT_OK);
    EXPECT_EQ_INT(mft_law_init(&L, 3, k, NULL), MFT_ERR_LAW);
    /* the same through the model configuration */
    cfg = mft_config_default();
    cfg.circ_default.nseg = 3;
    cfg.circ_default.k[0] = 0.9; cfg.circ_default.k[1] = -0.2; cfg.circ_default.k[2] = 0.6;
    cfg.circ_default.brk[0] = 1.3; cfg.circ_default.brk[1] = 0.2;
    EXPECT_EQ_INT(mft_model_init(&M, &cfg, msg, sizeof msg), MFT_ERR_LAW);
    cfg.circ_default.brk[0] = 0.2; cfg.circ_default.brk[1] = 1.3;
    EXPECT_EQ_INT(mft_model_init(&M, &cfg, msg, sizeof msg), MFT_OK);
    cfg.circ_default.nseg = 9;
    EXPECT_EQ_INT(mft_model_init(&M, &cfg, msg, sizeof msg), MFT_ERR_LAW);
    cfg.circ_default.nseg = 3;
    cfg.helic[2].nseg = 1; cfg.helic[2].k[0] = nan("");
    EXPECT_EQ_INT(mft_model_init(&M, &cfg, msg, sizeof msg), MFT_ERR_LAW);
    EXPECT_TRUE(strstr(msg, "helic") != NULL);
    cfg.helic[2].k[0] = 1.0;
    cfg.circ[1].nseg = 2; cfg.circ[1].k[0] = 1.0; cfg.circ[1].k[1] = 1.0; cfg.circ[1].brk[0] = -1.0;
    EXPECT_EQ_INT(mft_model_init(&M, &cfg, msg, sizeof msg), MFT_ERR_LAW);
    EXPECT_TRUE(strstr(msg, "circ") != NULL);
}

static void test_strips(void)
{
    mft_law tri, lin, gen;
    double kg[5] = {1.0, -1.0, 2.0, -1.0, 1.0}, bg[4] = {1.0, 2.5, 3.0, 5.0};
    mft_test_rng rng = {0x9e3779b97f4a7c15ULL};
    const mft_law *laws[3];
    int i, li;
    TEST_SECTION("strip integrals: exact Simpson vs quadrature, FD gradient and Hessian");
    mft_law_table_s1_circ(&tri);
    mft_law_table_s1_helic(&lin);
    mft_law_init(&gen, 5, kg, bg);
    laws[0] = &tri; laws[1] = &lin; laws[2] = &gen;
    /* wa == wb exactly: E = L Psi(w), g = L f(w)/2 each, h = L f'(w) [1/3, 1/6, 1/3] */
    {
        double ws[6] = {0.0, 0.1, 0.7, 1.36, 2.4, -0.05}, g[2], h[3], L = 2.5, E;
        for (i = 0; i < 6; ++i) {
            E = mft_strip_energy(&tri, L, ws[i], ws[i], g, h);
            EXPECT_NEAR(E, L * mft_law_energy(&tri, ws[i]), 1e-14);
            EXPECT_NEAR(g[0], 0.5 * L * mft_law_force(&tri, ws[i]), 1e-14);
            EXPECT_NEAR(g[1], 0.5 * L * mft_law_force(&tri, ws[i]), 1e-14);
            EXPECT_NEAR(h[0], L * mft_law_stiffness(&tri, ws[i]) / 3.0, 1e-14);
            EXPECT_NEAR(h[1], L * mft_law_stiffness(&tri, ws[i]) / 6.0, 1e-14);
            EXPECT_NEAR(h[2], L * mft_law_stiffness(&tri, ws[i]) / 3.0, 1e-14);
            check_strip(&tri, L, ws[i], ws[i], "wa==wb");
        }
        /* breakpoint exactly at an end, and wa == wb on a breakpoint */
        /* the Hessian jumps when an end sits on a breakpoint: no central FD there */
        check_strip_x(&tri, L, 0.2, 0.9, "end on breakpoint", 0);
        check_strip_x(&tri, L, 1.3, 0.05, "end on breakpoint", 0);
        mft_strip_energy(&tri, L, 0.2, 0.9, g, h);
        EXPECT_NEAR(h[0], -0.2 * L / 3.0, 1e-14); /* the whole strip is on the middle slope */
        EXPECT_NEAR(h[1], -0.2 * L / 6.0, 1e-14);
        E = mft_strip_energy(&tri, L, 1.3, 1.3, g, h);
        EXPECT_NEAR(E, L * 0.095, 1e-14);
        EXPECT_NEAR(g[0], 0.5 * L * -0.04, 1e-14);
    }
    /* wa, wb in every phase of every law, both orders */
    for (li = 0; li < 3; ++li) {
        const mft_law *law = laws[li];
        double edges[7];
        int ne = 0, a, b, rep;
        edges[ne++] = -0.3;
        for (i = 0; i + 1 < law->nseg; ++i) edges[ne++] = law->brk[i];
        edges[ne++] = (law->nseg > 1 ? law->brk[law->nseg - 2] : 1.0) + 1.5;
        for (a = 0; a + 1 < ne; ++a)
            for (b = 0; b + 1 < ne; ++b)
                for (rep = 0; rep < 6; ++rep) {
                    double wa = mft_test_uniform(&rng, edges[a], edges[a + 1]);
                    double wb = mft_test_uniform(&rng, edges[b], edges[b + 1]);
                    double L = mft_test_uniform(&rng, 0.04, 7.0);
                    check_strip(law, L, wa, wb, "random phase pair");
                    check_strip(law, L, wb, wa, "random phase pair, reversed");
                }
    }
    /* Table S1: explicitly straddling 0, 1 and 2 breakpoints, both orders */
    {
        double pairs[6][2] = {{0.05, 0.15}, {0.5, 1.1}, {1.5, 2.2}, {0.1, 0.9}, {0.9, 1.8}, {0.1, 1.9}};
        for (i = 0; i < 6; ++i) {
            check_strip(&tri, 4.1, pairs[i][0], pairs[i][1], "straddle");
            check_strip(&tri, 4.1, pairs[i][1], pairs[i][0], "straddle, reversed");
        }
    }
    /* nearly equal ends across a breakpoint: the Hessian changes over a 4e-9
     * window, FD cannot resolve it; check against the hand split instead */
    {
        double wa = 0.2 - 1e-9, wb = 0.2 + 3e-9, g[2], h[3], hh[3], E;
        E = mft_strip_energy(&tri, 4.1, wa, wb, g, h);
        hand_hess_one_break(4.1, 0.9, -0.2, (0.2 - wa) / (wb - wa), hh);
        EXPECT_NEAR(h[0], hh[0], 1e-12);
        EXPECT_NEAR(h[1], hh[1], 1e-12);
        EXPECT_NEAR(h[2], hh[2], 1e-12);
        EXPECT_NEAR(E, 4.1 * 0.018, 1e-9);
        EXPECT_NEAR(g[0], 0.5 * 4.1 * 0.18, 1e-8);
        E = mft_strip_energy(&tri, 4.1, wb, wa, g, h); /* reversed: t_b mirrored */
        hand_hess_one_break(4.1, -0.2, 0.9, (0.2 - wb) / (wa - wb), hh);
        EXPECT_NEAR(h[0], hh[0], 1e-12);
        EXPECT_NEAR(h[2], hh[2], 1e-12);
        /* and one crossing at t_b = 0.3 with a well-separated strip */
        mft_strip_energy(&tri, 2.0, 0.2 - 0.3, 0.2 + 0.7, NULL, h);
        hand_hess_one_break(2.0, 0.9, -0.2, 0.3, hh);
        EXPECT_NEAR(h[0], hh[0], 1e-13);
        EXPECT_NEAR(h[1], hh[1], 1e-13);
        EXPECT_NEAR(h[2], hh[2], 1e-13);
    }
    printf("   strip: worst Hessian rel. error vs FD %.2e, %d failing cases\n", worst_strip, n_fail_strip);
    /* phase fractions: Table S1 strip from 0 to 2 mm: 0.2/2 closed, 1.1/2 spinodal, 0.7/2 open */
    {
        double fr[3];
        mft_strip_phase_fractions(&tri, 0.0, 2.0, fr);
        EXPECT_NEAR(fr[0], 0.1, 1e-15);
        EXPECT_NEAR(fr[1], 0.55, 1e-15);
        EXPECT_NEAR(fr[2], 0.35, 1e-15);
        mft_strip_phase_fractions(&tri, 2.0, 0.0, fr);
        EXPECT_NEAR(fr[2], 0.35, 1e-15);
        mft_strip_phase_fractions(&tri, 0.5, 0.5, fr);
        EXPECT_NEAR(fr[1], 1.0, 0.0);
    }
}

int main(void)
{
    printf("test_laws (mft %s)\n", mft_version());
    test_hand_values();
    test_stable_phases();
    test_invalid_laws();
    test_strips();
    return mft_test_report();
}
