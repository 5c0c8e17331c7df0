/* test_kinematics.c - module kinematics (S5.A), constraints g_C, g_F (S6),
 * connectors SPC/TPC (S5.B) and the chain end point / slope (S8).
 *
 * Values at q = 0; values against the SI's formulas written out by hand;
 * gradients and Hessians against central finite differences. The library
 * exposes the kinematic values directly and their derivatives through the
 * assembled Jacobian: the residual is linear in the multipliers, so
 *   J(x with mu_k = 1) - J(x with mu_k = 0)  (q block) = Hessian of g_k,
 *   column of lambda_k in the q rows                 = -dw_k/dq,
 * and under an end load the potential's gradient and Hessian minus the
 * unloaded ones are -F dP/dq and -F d2P/dq2. Error metric: |a-b| / max(|a|,
 * |b|, 1e-3 * largest entry), bound 1e-6.
 * Then the literal-reading consequences of docs/MODEL.md §2, §5 and §7, with numbers. */
#include "mft.h"
#include "tests/mft_test.h"
#include "tests/test_common.h"

#define NXMAX 80
static const double TOL = 1e-6, FLOOR = 1e-3, HFD = 1e-6, HFD2 = 1e-5, HABS = 1e-3; /* HABS: absolute floor (Hessian entries are O(1) or larger) */
static double J0[NXMAX * NXMAX], J1[NXMAX * NXMAX], Jp[NXMAX * NXMAX], Jm[NXMAX * NXMAX];
static double worst_grad = 0.0, worst_hess = 0.0;

static void jac(const mft_model *M, const mft_load *ld, const double *x, double *J)
{
    static double r[NXMAX];
    int st = mft_residual(M, ld, x, r, J);
    if (st != MFT_OK) printf("  mft_residual failed %d\n", st);
}

static void note_err(double e, int hess)
{
    if (hess) { if (e > worst_hess) worst_hess = e; }
    else if (e > worst_grad) worst_grad = e;
}

/* Gradient of a scalar (the callback) vs an analytic gradient, and the Hessian
 * (q block of Jdiff = J1 - J0, times sgn) vs FD of the analytic gradient
 * (column `col` of the Jacobian, times sgn, taken from J at q +- h). */
typedef double (*scalar_fn)(const mft_model *M, const double *q, int which);

static void check_scalar(const mft_model *M, const double *x0, int col, double sgn, scalar_fn fn, int which,
                         const char *what)
{
    int nq = M->nq, n = mft_model_nx(M, MFT_CONTROL_FORCE), i, k;
    double ga[4 * MFT_MAX_MODULES] = {0}, gf[4 * MFT_MAX_MODULES] = {0}, x[NXMAX], e;
    static double Ha[64 * 64], Hf[64 * 64];
    char buf[200];
    memcpy(x, x0, sizeof(double) * (size_t)n);
    x[col] = 0.0;
    jac(M, NULL, x, J0);
    for (i = 0; i < nq; ++i) ga[i] = sgn * J0[i * n + col];
    /* gradient by FD of the value */
    for (i = 0; i < nq; ++i) {
        double xp[NXMAX], xm[NXMAX];
        memcpy(xp, x, sizeof(double) * (size_t)n); memcpy(xm, x, sizeof(double) * (size_t)n);
        xp[i] += HFD; xm[i] -= HFD;
        gf[i] = (fn(M, xp, which) - fn(M, xm, which)) / (2 * HFD);
    }
    e = tc_vec_err(ga, gf, nq, FLOOR, NULL);
    note_err(e, 0);
    snprintf(buf, sizeof buf, "%s: gradient vs FD of the value, rel err %.2e", what, e);
    mft_test_record_(e < TOL, __FILE__, __LINE__, buf);
    /* Hessian through the multiplier */
    x[col] = 1.0;
    jac(M, NULL, x, J1);
    x[col] = 0.0;
    /* the multiplier enters as +mu g (constraints, sgn = +1) and -lambda w
     * (contacts, sgn = -1): the q block difference is +d2g or -d2w, so the
     * Hessian of the scalar is (J1 - J0) * sgn in both cases */
    for (i = 0; i < nq; ++i)
        for (k = 0; k < nq; ++k) Ha[i * nq + k] = sgn * (J1[i * n + k] - J0[i * n + k]);
    for (k = 0; k < nq; ++k) {
        double xp[NXMAX], xm[NXMAX];
        memcpy(xp, x, sizeof(double) * (size_t)n); memcpy(xm, x, sizeof(double) * (size_t)n);
        double d1[NXMAX];
        xp[k] += HFD; xm[k] -= HFD;
        jac(M, NULL, xp, Jp);
        jac(M, NULL, xm, Jm);
        for (i = 0; i < nq; ++i) d1[i] = (Jp[i * n + col] - Jm[i * n + col]) / (2 * HFD);
        /* Richardson with HFD/2 (the soft-min gap curves on the scale eps) */
        xp[k] = x[k] + 0.5 * HFD; xm[k] = x[k] - 0.5 * HFD;
        jac(M, NULL, xp, Jp);
        jac(M, NULL, xm, Jm);
        for (i = 0; i < nq; ++i) Hf[i * nq + k] = sgn * (4.0 * (Jp[i * n + col] - Jm[i * n + col]) / HFD - d1[i]) / 3.0;
    }
    /* absolute floor 1e-4: the FD of a Jacobian column carries round-off of
     * ~1e-10 (a soft-min gap whose weights are exp(-d/eps) ~ 1e-50 has Hessian
     * entries that are zero to every digit that matters); any Hessian error
     * above ~1e-10 still fails */
    e = tc_vec_err_abs(Ha, Hf, nq * nq, FLOOR, 1e-4, NULL);
    note_err(e, 1);
    snprintf(buf, sizeof buf, "%s: Hessian vs FD of the gradient, rel err %.2e", what, e);
    mft_test_record_(e < TOL, __FILE__, __LINE__, buf);
}

static double fn_g(const mft_model *M, const double *q, int which)
{
    double g[2];
    mft_module_constraints(M, q, which / 2, g);
    return g[which % 2];
}
static double fn_w(const mft_model *M, const double *q, int which)
{
    double w[2];
    mft_module_elongations(M, q, which / 2, w);
    return w[which % 2];
}
static double fn_gap(const mft_model *M, const double *q, int j)
{
    double w[4], mn;
    int np = mft_connector_elongations(M, q, j, w), p;
    mn = w[0];
    for (p = 0; p < 2 * np; ++p) if (w[p] < mn) mn = w[p];
    return mn;
}
static double fn_end(const mft_model *M, const double *q, int which)
{
    mft_end e;
    mft_end_outputs(M, q, &e);
    return which == 0 ? e.uz : (which == 1 ? e.us : e.theta);
}

static void test_reference(void)
{
    const char *pat[6][2] = {{"STSTS", "ssssss"}, {"TTTTT", "smsmsm"}, {"SSSSS", "mmmmmm"}, {"TSTST", "msmsms"},
                             {"SSSSS", "ssssss"}, {"TTSST", "ssssss"}};
    int p, m, nd, j;
    TEST_SECTION("q = 0: all elongations and constraints zero, nodes at the reference (Eq. 15 and face gaps)");
    for (p = 0; p < 12; ++p) {
        mft_model M;
        double q[4 * MFT_MAX_MODULES], X[MFT_MAX_MODULES * MFT_NODES * 2], w[4], g[2];
        double maxabs = 0.0, nodeerr = 0.0;
        mft_end e;
        int np;
        tc_conform = p >= 6 ? MFT_CONFORM_FACES : MFT_CONFORM_EQ15;
        if (tc_model(&M, 6, pat[p % 6][0], pat[p % 6][1], 1) != MFT_OK) { tc_conform = MFT_CONFORM_DEFAULT; EXPECT_TRUE(0); continue; }
        tc_conform = MFT_CONFORM_DEFAULT;
        memset(q, 0, sizeof q);
        for (m = 0; m < M.N; ++m) {
            mft_module_elongations(&M, q, m, w);
            mft_module_constraints(&M, q, m, g);
            maxabs = fmax(maxabs, fmax(fmax(fabs(w[0]), fabs(w[1])), fmax(fabs(g[0]), fabs(g[1]))));
        }
        for (j = 0; j + 1 < M.N; ++j) {
            np = mft_connector_elongations(&M, q, j, w);
            /* Eq. 15 (and any interface touching an s-mirror): SPC 1 pair, TPC 2;
             * face gaps: 1 pair only where two whole faces meet (standard -> z) */
            if (M.conform == MFT_CONFORM_EQ15 || M.mir[j] == 1 || M.mir[j + 1] == 1) EXPECT_EQ_INT(np, M.con[j] == MFT_CON_SPC ? 1 : 2);
            else EXPECT_EQ_INT(np, M.mir[j] != 2 && M.mir[j + 1] == 2 ? 1 : 2);
            for (m = 0; m < 2 * np; ++m) maxabs = fmax(maxabs, fabs(w[m]));
        }
        EXPECT_NEAR(maxabs, 0.0, 0.0);
        mft_end_outputs(&M, q, &e);
        EXPECT_NEAR(e.uz, 0.0, 0.0);
        EXPECT_NEAR(e.us, 0.0, 0.0);
        EXPECT_NEAR(e.theta, 0.0, 0.0);
        /* nodes: module m is the reference module shifted by m*l; a mirrored
         * module is reflected s -> -s */
        mft_global_nodes(&M, q, X);
        for (m = 0; m < M.N; ++m)
            for (nd = 0; nd < MFT_NODES; ++nd) {
                double z = M.node0[nd][0] + m * M.l, s = M.sig[m] * M.node0[nd][1];
                nodeerr = fmax(nodeerr, fabs(X[(m * MFT_NODES + nd) * 2] - z));
                nodeerr = fmax(nodeerr, fabs(X[(m * MFT_NODES + nd) * 2 + 1] - s));
            }
        EXPECT_NEAR(nodeerr, 0.0, 1e-14);
        /* D = E and C = F in the reference state (Eq. 17) */
        EXPECT_NEAR(X[MFT_NODE_D * 2 + 1], X[MFT_NODE_E * 2 + 1], 0.0);
        EXPECT_NEAR(X[MFT_NODE_C * 2 + 1], X[MFT_NODE_F * 2 + 1], 0.0);
    }
}

static void test_hand_formulas(void)
{
    mft_test_rng rng = {12345};
    int rep;
    TEST_SECTION("connector elongations and g_C, g_F against Eqs. 15, 18 written out by hand");
    for (rep = 0; rep < 20; ++rep) {
        mft_model M;
        double q[4 * MFT_MAX_MODULES], w[4], g[2];
        int N = 3, np;
        tc_conform = MFT_CONFORM_EQ15; /* Eq. 15 as written; the face gaps have their own section below */
        tc_model(&M, N, rep % 2 ? "ST" : "TS", rep % 4 < 2 ? "sss" : "msm", 0);
        tc_conform = MFT_CONFORM_DEFAULT;
        tc_random_q(&M, &rng, q, 0.3);
        /* interface 0 joins module 0 (k) to module 1 (n) */
        np = mft_connector_elongations(&M, q, 0, w);
        {
            double gam = q[3 * N], tn1 = tan(M.sig[1] * q[3 + 1]), tn2 = tan(M.sig[1] * q[3 + 2]);
            double tk1 = tan(M.sig[0] * q[1]), tk2 = tan(M.sig[0] * q[2]);
            if (M.con[0] == MFT_CON_SPC) {
                EXPECT_EQ_INT(np, 1);
                EXPECT_NEAR(w[0], gam, 1e-15);
                EXPECT_NEAR(w[1], gam - M.H * tn1, 1e-13); /* w(H) = gamma - H tan(phi1^(n)) */
            } else {
                EXPECT_EQ_INT(np, 2);
                EXPECT_NEAR(w[0], gam, 1e-15);
                EXPECT_NEAR(w[1], gam + M.H1 * (tn1 - tk1), 1e-13);
                EXPECT_NEAR(w[2], gam, 1e-15);
                EXPECT_NEAR(w[3], gam + M.H2 * (tn2 - tk2), 1e-13);
            }
        }
        /* g_C = (r_C - r0_C).n_c, r_C = R(phi1)[l,H] + [u,0]; g_F likewise with
         * r_F = R(phi2)([l,H]-[0,H]) + [0,H] + [u,0], module frame (sig*phi) */
        {
            double u = q[0], a1 = M.sig[0] * q[1], a2 = M.sig[0] * q[2], c1 = cos(a1), s1 = sin(a1), c2 = cos(a2), s2 = sin(a2);
            double rC[2], rF[2];
            rC[0] = c1 * M.l - s1 * M.H + u; rC[1] = s1 * M.l + c1 * M.H;
            rF[0] = c2 * M.l + u; rF[1] = s2 * M.l + M.H;
            mft_module_constraints(&M, q, 0, g);
            EXPECT_NEAR(g[0], (rC[0] - M.l) * M.cb + (rC[1] - M.H) * M.sb, 1e-13);
            EXPECT_NEAR(g[1], (rF[0] - M.l) * M.cb + (rF[1] - M.H) * M.sb, 1e-13);
        }
    }
}

/* The default face gaps (docs/MODEL.md §4) written out by hand for the four
 * face combinations: whole | split (standard -> standard), whole | whole
 * (standard -> mirrored in z), split | split (z -> standard) and split | whole
 * (z -> z), each behind an SPC (frame turned with phi1 of module k) and a
 * TPC (frame not turned). Heights 0, H1 (pair 1) and H, H1 (pair 2). */
static void test_face_formulas(void)
{
    static const char *hands[4] = {"ss", "sz", "zs", "zz"};
    mft_test_rng rng = {2468};
    int rep;
    TEST_SECTION("face gaps (MFT_CONFORM_FACES) written out by hand for every face combination");
    tc_conform = MFT_CONFORM_FACES;
    for (rep = 0; rep < 32; ++rep) {
        mft_model M;
        double q[4 * MFT_MAX_MODULES], w[4], e[4];
        int hs = rep % 4, tpc = (rep / 4) % 2, np, ks = hands[hs][0] == 'z', ns = hands[hs][1] != 'z', i;
        tc_model(&M, 2, tpc ? "T" : "S", hands[hs], 0);
        tc_random_q(&M, &rng, q, 0.3);
        np = mft_connector_elongations(&M, q, 0, w);
        {
            double g = q[6], t1n = tan(q[4]), t2n = tan(q[5]), th = tpc ? 0.0 : q[1], H = M.H, H1 = M.H1;
            double zk1 = tan(q[1] - th), zk2 = tan(q[2] - th);
            /* profiles Z(h): whole / piece 1 -h tan(phi1 - th); piece 2 of a split face through G */
#define ZK(h, p) ((p) && ks ? H * sin(th) + (H * cos(th) - (h)) * zk2 : -(h) * zk1)
#define ZN(h, p) ((p) && ns ? (H - (h)) * t2n : -(h) * t1n)
            e[0] = g + ZN(0.0, 0) - ZK(0.0, 0);
            if (!ks && !ns) { e[1] = g + ZN(H, 0) - ZK(H, 0); e[2] = e[3] = 0.0; }
            else {
                e[1] = g + ZN(H1, 0) - ZK(H1, 0);
                e[2] = g + ZN(H, 1) - ZK(H, 1);
                e[3] = g + ZN(H1, 1) - ZK(H1, 1);
            }
#undef ZK
#undef ZN
            EXPECT_EQ_INT(np, !ks && !ns ? 1 : 2);
            for (i = 0; i < 2 * np; ++i) EXPECT_NEAR(w[i], e[i], 1e-12);
            /* Eq. 15 is the special case of the faces it assumes: SPC whole |
             * whole, and TPC split | split with pair 1's sign that of the SPC */
            if (!tpc && !ks && !ns) EXPECT_NEAR(w[1], g - H * t1n, 1e-12);
            if (tpc && ks && ns) {
                EXPECT_NEAR(w[1], g - H1 * (t1n - tan(q[1])), 1e-12);
                EXPECT_NEAR(w[2], g, 1e-15);
                EXPECT_NEAR(w[3], g + M.H2 * (t2n - tan(q[2])), 1e-12);
            }
        }
    }
    tc_conform = MFT_CONFORM_DEFAULT;
}

static void test_derivatives(void)
{
    const char *pat[9][3] = {{"ST", "sss", "std SPC,TPC"}, {"TS", "sss", "std TPC,SPC"}, {"ST", "mmm", "mirrored SPC,TPC"},
                             {"TS", "msm", "alternating TPC,SPC"}, {"SS", "smm", "SPC,SPC"}, {"TT", "mss", "TPC,TPC"},
                             {"ST", "szs", "alt-z SPC,TPC"}, {"TS", "zsz", "alt-z TPC,SPC"}, {"SS", "zzs", "z SPC,SPC"}};
    mft_test_rng rng = {777};
    int p, rep, m, j;
    TEST_SECTION("gradients and Hessians of g_C, g_F, w0, wa, connector gaps (FD; Eq. 15 and face gaps)");
    for (p = 0; p < 18; ++p)
        for (rep = 0; rep < 3; ++rep) {
            mft_model M;
            double x[NXMAX];
            int n;
            char what[120];
            tc_conform = p >= 9 ? MFT_CONFORM_FACES : MFT_CONFORM_EQ15;
            tc_model(&M, 3, pat[p % 9][0], pat[p % 9][1], 1);
            tc_conform = MFT_CONFORM_DEFAULT;
            n = mft_model_nx(&M, MFT_CONTROL_FORCE);
            memset(x, 0, sizeof x);
            tc_random_q(&M, &rng, x, 0.3);
            (void)n;
            for (m = 0; m < M.N; ++m) {
                snprintf(what, sizeof what, "%s%s g_C[%d]", pat[p % 9][2], p >= 9 ? " faces" : "", m);
                check_scalar(&M, x, M.nq + 2 * m, 1.0, fn_g, 2 * m, what);
                snprintf(what, sizeof what, "%s g_F[%d]", pat[p % 9][2], m);
                check_scalar(&M, x, M.nq + 2 * m + 1, 1.0, fn_g, 2 * m + 1, what);
                snprintf(what, sizeof what, "%s w0[%d]", pat[p % 9][2], m);
                check_scalar(&M, x, M.nq + M.nmu + 2 * m, -1.0, fn_w, 2 * m, what);
                snprintf(what, sizeof what, "%s wa[%d]", pat[p % 9][2], m);
                check_scalar(&M, x, M.nq + M.nmu + 2 * m + 1, -1.0, fn_w, 2 * m + 1, what);
            }
            for (j = 0; j + 1 < M.N; ++j) {
                snprintf(what, sizeof what, "%s connector gap[%d]", pat[p % 9][2], j);
                check_scalar(&M, x, M.nq + M.nmu + 2 * M.N + j, -1.0, fn_gap, j, what);
            }
        }
}

/* Potential (helical + connector strips through the kinematics) and the
 * chain's end point and slope through the end loads. */
static void test_potential_and_chain(void)
{
    const char *pat[7][3] = {{"STS", "ssss", "std S,T,S"}, {"TST", "ssss", "std T,S,T"}, {"STS", "mmmm", "mirrored S,T,S"},
                             {"SST", "smsm", "alt S,S,T"}, {"TTS", "msms", "alt T,T,S"},
                             {"STS", "szsz", "alt-z S,T,S"}, {"TSS", "zzsz", "z-mirrored T,S,S"}};
    mft_test_rng rng = {4242};
    int p, rep, i, k, c, ch;
    static double Ha[64 * 64], Hb[64 * 64], Hf[64 * 64];
    TEST_SECTION("potential gradient/Hessian; end point, end slope and their derivatives via loads (clamped and literal chain; Eq. 15 and face gaps)");
    for (ch = 0; ch < 3; ++ch)
    for (p = 0; p < 7; ++p)
        for (rep = 0; rep < 3; ++rep) {
            mft_model M;
            double q[4 * MFT_MAX_MODULES], ga[64], gb[64], gf[64], e;
            int nq;
            char buf[200];
            mft_load ld[3];
            tc_chain = ch == 1 ? MFT_CHAIN_LITERAL : MFT_CHAIN_CLAMPED;
            tc_conform = ch == 2 ? MFT_CONFORM_FACES : MFT_CONFORM_EQ15;
            tc_model(&M, 4, pat[p][0], pat[p][1], 0);
            tc_chain = MFT_CHAIN_DEFAULT;
            tc_conform = MFT_CONFORM_DEFAULT;
            nq = M.nq;
            tc_random_q(&M, &rng, q, 0.3);
            /* unloaded potential: gradient vs FD of the value, Hessian vs FD of the gradient */
            mft_potential(&M, NULL, q, ga, Ha);
            for (i = 0; i < nq; ++i) {
                double qp[64], qm[64], gp[64], gm[64];
                memcpy(qp, q, sizeof(double) * (size_t)nq); memcpy(qm, q, sizeof(double) * (size_t)nq);
                qp[i] += HFD; qm[i] -= HFD;
                gf[i] = (mft_potential(&M, NULL, qp, NULL, NULL) - mft_potential(&M, NULL, qm, NULL, NULL)) / (2 * HFD);
                mft_potential(&M, NULL, qp, gp, NULL);
                mft_potential(&M, NULL, qm, gm, NULL);
                for (k = 0; k < nq; ++k) Hf[k * nq + i] = (gp[k] - gm[k]) / (2 * HFD);
            }
            e = tc_vec_err(ga, gf, nq, FLOOR, NULL); note_err(e, 0);
            snprintf(buf, sizeof buf, "%s: potential gradient rel err %.2e", pat[p][2], e);
            mft_test_record_(e < TOL, __FILE__, __LINE__, buf);
            e = tc_vec_err(Ha, Hf, nq * nq, FLOOR, NULL); note_err(e, 1);
            snprintf(buf, sizeof buf, "%s: potential Hessian rel err %.2e", pat[p][2], e);
            mft_test_record_(e < TOL, __FILE__, __LINE__, buf);
            /* loads one at a time: Fz -> Pz, Fs -> Ps, M -> theta */
            memset(ld, 0, sizeof ld);
            ld[0].Fz = 1.0; ld[1].Fs = 1.0; ld[2].M = 1.0;
            for (c = 0; c < 3; ++c) {
                static const char *nm[3] = {"end point z", "end point s", "end slope"};
                mft_potential(&M, NULL, q, ga, Ha);
                mft_potential(&M, &ld[c], q, gb, Hb);
                for (i = 0; i < nq; ++i) gb[i] = -(gb[i] - ga[i]); /* dP/dq */
                for (i = 0; i < nq * nq; ++i) Hb[i] = -(Hb[i] - Ha[i]); /* d2P/dq2 */
                for (i = 0; i < nq; ++i) {
                    double qp[64], qm[64], g1[64], g2[64], h1[64], h2[64];
                    memcpy(qp, q, sizeof(double) * (size_t)nq); memcpy(qm, q, sizeof(double) * (size_t)nq);
                    qp[i] += HFD; qm[i] -= HFD;
                    gf[i] = (fn_end(&M, qp, c) - fn_end(&M, qm, c)) / (2 * HFD);
                    /* the loaded-minus-unloaded gradient cancels the internal part:
                     * a wider step keeps that roundoff below the bound */
                    qp[i] = q[i] + HFD2; qm[i] = q[i] - HFD2;
                    mft_potential(&M, NULL, qp, g1, NULL); mft_potential(&M, &ld[c], qp, h1, NULL);
                    mft_potential(&M, NULL, qm, g2, NULL); mft_potential(&M, &ld[c], qm, h2, NULL);
                    for (k = 0; k < nq; ++k) Hf[k * nq + i] = -((h1[k] - g1[k]) - (h2[k] - g2[k])) / (2 * HFD2);
                }
                e = tc_vec_err(gb, gf, nq, FLOOR, NULL); note_err(e, 0);
                snprintf(buf, sizeof buf, "%s: %s gradient rel err %.2e", pat[p][2], nm[c], e);
                mft_test_record_(e < TOL, __FILE__, __LINE__, buf);
                e = tc_vec_err_abs(Hb, Hf, nq * nq, FLOOR, HABS, NULL); note_err(e, 1); /* theta is linear: Hessian 0 */
                snprintf(buf, sizeof buf, "%s: %s Hessian rel err %.2e", pat[p][2], nm[c], e);
                mft_test_record_(e < TOL, __FILE__, __LINE__, buf);
            }
            /* combined load: q block of the Jacobian vs FD of the residual */
            {
                mft_load L;
                int n = mft_model_nx(&M, MFT_CONTROL_FORCE);
                double x[NXMAX], r1[NXMAX], r2[NXMAX], Ja[64 * 64];
                memset(&L, 0, sizeof L);
                L.Fz = 0.7; L.Fs = -0.3; L.M = 0.4;
                memset(x, 0, sizeof x);
                memcpy(x, q, sizeof(double) * (size_t)nq);
                jac(&M, &L, x, J0);
                for (i = 0; i < nq; ++i)
                    for (k = 0; k < nq; ++k) Ja[i * nq + k] = J0[i * n + k];
                for (k = 0; k < nq; ++k) {
                    double xp[NXMAX], xm[NXMAX];
                    memcpy(xp, x, sizeof x); memcpy(xm, x, sizeof x);
                    xp[k] += HFD; xm[k] -= HFD;
                    mft_residual(&M, &L, xp, r1, NULL);
                    mft_residual(&M, &L, xm, r2, NULL);
                    for (i = 0; i < nq; ++i) Hf[i * nq + k] = (r1[i] - r2[i]) / (2 * HFD);
                }
                e = tc_vec_err(Ja, Hf, nq * nq, FLOOR, NULL); note_err(e, 1);
                snprintf(buf, sizeof buf, "%s: loaded q-block Jacobian vs FD of residual, rel err %.2e", pat[p][2], e);
                mft_test_record_(e < TOL, __FILE__, __LINE__, buf);
            }
        }
}

/* Constraint manifold of one standard module: given phi1, solve g_C = 0 for
 * u and g_F = 0 for phi2 in closed form from Eq. 18 (hand formulas),
 *   g_C = (c1-1)(l cb + H sb) + s1 (l sb - H cb) + u cb
 *   g_F = l (cos(phi2 - beta) - cb) + u cb. */
static void manifold(const mft_model *M, double phi1, double q[3])
{
    double c1 = cos(phi1), s1 = sin(phi1), h = sin(0.5 * phi1), cm1 = -2.0 * h * h, u, arg;
    (void)c1;
    u = -(cm1 * (M->l * M->cb + M->H * M->sb) + s1 * (M->l * M->sb - M->H * M->cb)) / M->cb;
    arg = M->cb * (1.0 - u / M->l);
    q[0] = u;
    q[1] = phi1;
    q[2] = M->beta - acos(arg);
}

static void test_model_notes(void)
{
    mft_model M, M5;
    double q[3], w[2], g[2], X[MFT_NODES * 2];
    int i;
    TEST_SECTION("docs/MODEL.md §2: sign of Eq. 12");
    tc_model(&M, 1, NULL, "s", 0);
    {
        double phis[4] = {-0.2, -0.05, -0.01, -0.001}, worst_g = 0.0, worst_sign = 0.0;
        for (i = 0; i < 4; ++i) {
            double nsp[2], lit0, lita;
            manifold(&M, phis[i], q);
            mft_module_constraints(&M, q, 0, g);
            worst_g = fmax(worst_g, fmax(fabs(g[0]), fabs(g[1])));
            mft_module_elongations(&M, q, 0, w);
            mft_global_nodes(&M, q, X); /* N = 1: global = local (Eq. 9) */
            nsp[0] = -M.sb; nsp[1] = M.cb;
            /* Eq. 12 literally: w = (r_D - r_E).n_sp, (r_C - r_F).n_sp */
            lit0 = (X[MFT_NODE_D * 2] - X[MFT_NODE_E * 2]) * nsp[0] + (X[MFT_NODE_D * 2 + 1] - X[MFT_NODE_E * 2 + 1]) * nsp[1];
            lita = (X[MFT_NODE_C * 2] - X[MFT_NODE_F * 2]) * nsp[0] + (X[MFT_NODE_C * 2 + 1] - X[MFT_NODE_F * 2 + 1]) * nsp[1];
            printf("   phi1 = %+.3f: u = %+.3e phi2 = %+.3e | library w0 = %+.4e wa = %+.4e | literal Eq.12 w0 = %+.4e wa = %+.4e\n",
                   phis[i], q[0], q[2], w[0], w[1], lit0, lita);
            EXPECT_TRUE(w[1] > 0.0);           /* opening is positive in the library */
            EXPECT_TRUE(lita < 0.0);           /* ... and negative as Eq. 12 is written */
            EXPECT_NEAR(lita, -w[1], 1e-12 * (1.0 + fabs(w[1])));
            EXPECT_NEAR(lit0, -w[0], 1e-12);
            worst_sign = fmax(worst_sign, fabs(lita + w[1]));
        }
        EXPECT_NEAR(worst_g, 0.0, 1e-13); /* the hand-solved manifold satisfies the library's g_C, g_F */
    }
    TEST_SECTION("docs/MODEL.md §2: the helical BiPlan is a wedge");
    {
        double ph[4] = {1e-2, 1e-3, 1e-4, 1e-5}, r0[4], ra[4], r0p[4], rap[4];
        double wmin = HUGE_VAL, wmax_a = 0.0;
        int n = 0;
        for (i = 0; i < 4; ++i) {
            manifold(&M, -ph[i], q); mft_module_elongations(&M, q, 0, w);
            r0[i] = w[0] / (ph[i] * ph[i]); ra[i] = w[1] / -ph[i];
            manifold(&M, ph[i], q); mft_module_elongations(&M, q, 0, w);
            r0p[i] = w[0] / (ph[i] * ph[i]); rap[i] = w[1] / ph[i];
            printf("   |phi1| = %.0e: w0/phi1^2 = %.6f (phi1<0) %.6f (phi1>0);  wa/phi1 = %.6f (phi1<0) %.6f (phi1>0)\n", ph[i],
                   r0[i], r0p[i], ra[i], rap[i]);
        }
        /* convergence: successive ratios agree ever more closely; limit > 0 */
        EXPECT_TRUE(r0[3] > 0.0);
        EXPECT_TRUE(fabs(r0[3] - r0[2]) < 0.2 * fabs(r0[2] - r0[1]) + 1e-6 * fabs(r0[3]));
        EXPECT_REL(r0[3], r0p[3], 1e-3, 0.0); /* same limit from both sides: even in phi1 */
        EXPECT_TRUE(fabs(ra[3] - ra[2]) < 0.2 * fabs(ra[2] - ra[1]) + 1e-6 * fabs(ra[3]));
        EXPECT_REL(ra[3], rap[3], 1e-3, 0.0); /* wa/phi1 has one limit from both sides: first order */
        EXPECT_TRUE(ra[3] < 0.0);             /* opening (wa > 0) for phi1 < 0 */
        /* the limit of w0/phi1^2 is H (2 pi mm here): w0 ~ H phi1^2 */
        printf("   limits: w0/phi1^2 -> %.6f (H = %.6f), wa/phi1 -> %.6f\n", r0[3], M.H, ra[3]);
        /* w0 >= 0 on the manifold, phi1 in [-0.3, 0.3] */
        for (i = -300; i <= 300; ++i) {
            manifold(&M, i * 1e-3, q);
            mft_module_elongations(&M, q, 0, w);
            if (w[0] < wmin) wmin = w[0];
            if (fabs(w[1]) > wmax_a) wmax_a = fabs(w[1]);
            ++n;
        }
        printf("   sampled %d points of phi1 in [-0.3, 0.3]: min w0 = %.3e, max |wa| = %.3e\n", n, wmin, wmax_a);
        EXPECT_TRUE(wmin >= 0.0);
    }
    TEST_SECTION("docs/MODEL.md §7: H = 2 pi R (default) gives H1 = 2 pi R - l tan(beta) = 6.331 mm; pi R gives 0.0478 mm");
    tc_model(&M, 6, NULL, NULL, 0);
    EXPECT_NEAR(M.H, TC_PI * 4.0, 1e-14);
    EXPECT_NEAR(mft_model_fold_length(&M), M.H, 0.0);
    EXPECT_NEAR(M.H1, TC_PI * 4.0 - 3.6 * tan(TC_PI / 3.0), 1e-14);
    EXPECT_NEAR(M.H1, 6.3310, 5e-5);
    printf("   H1 = %.6f mm, H2 = %.6f mm\n", M.H1, M.H2);
    {
        mft_config c = mft_config_default();
        mft_model Mh;
        c.H_factor = 1.0;
        EXPECT_EQ_INT(mft_model_init(&Mh, &c, NULL, 0), MFT_OK);
        EXPECT_NEAR(Mh.H1, TC_PI * 2.0 - 3.6 * tan(TC_PI / 3.0), 1e-14);
        EXPECT_NEAR(Mh.H1, 0.0478, 5e-5);
    }
    TEST_SECTION("docs/MODEL.md §5 clamped chain: no module's own u moves the reconstruction; the base face is fixed");
    {
        mft_test_rng rng = {31};
        static const char *cons[3] = {"STST", "TSTS", "SSTT"}, *hands[3] = {"sssss", "smsms", "szszs"};
        int pi, rep, m, nd;
        for (pi = 0; pi < 3; ++pi)
            for (rep = 0; rep < 4; ++rep) {
                double qq[4 * MFT_MAX_MODULES], X0[5 * MFT_NODES * 2], X1[5 * MFT_NODES * 2], dmax = 0.0, bmax = 0.0;
                tc_model(&M5, 5, cons[pi], hands[pi], 0);
                tc_random_q(&M5, &rng, qq, 0.3);
                mft_global_nodes(&M5, qq, X0);
                for (m = 0; m < M5.N; ++m) qq[3 * m] += 0.37; /* every own translation */
                mft_global_nodes(&M5, qq, X1);
                for (nd = 0; nd < 5 * MFT_NODES * 2; ++nd) dmax = fmax(dmax, fabs(X1[nd] - X0[nd]));
                /* module 0's pivots A and G (its base face ends) stay at the reference */
                bmax = fmax(fabs(X1[MFT_NODE_A * 2]), fabs(X1[MFT_NODE_A * 2 + 1]));
                bmax = fmax(bmax, fabs(X1[MFT_NODE_G * 2]));
                bmax = fmax(bmax, fabs(fabs(X1[MFT_NODE_G * 2 + 1]) - M5.H));
                EXPECT_NEAR(dmax, 0.0, 0.0);
                EXPECT_NEAR(bmax, 0.0, 1e-15);
            }
    }
    TEST_SECTION("docs/MODEL.md §5 literal chain (option): Delta_m = gamma_m - u_m + l cancels module m's translation");
    tc_chain = MFT_CHAIN_LITERAL;
    {
        mft_test_rng rng = {99};
        double qq[4 * MFT_MAX_MODULES], gz[64], dz_spc;
        int rep, nq, iu;
        mft_load F;
        memset(&F, 0, sizeof F);
        F.Fz = 1.0;
        tc_model(&M5, 5, "STST", NULL, 0); /* last interface TPC */
        nq = M5.nq; iu = 3 * (M5.N - 1);
        memset(qq, 0, sizeof qq);
        mft_potential(&M5, &F, qq, gz, NULL); /* q = 0: internal gradient 0, so gz = -dPz/dq */
        EXPECT_NEAR(gz[iu], 0.0, 1e-15);
        EXPECT_NEAR(-gz[3 * M5.N + M5.N - 2], 1.0, 1e-15); /* the last gamma moves the end 1:1 */
        {
            double zp, zm;
            qq[iu] = 1e-6; zp = fn_end(&M5, qq, 0);
            qq[iu] = -1e-6; zm = fn_end(&M5, qq, 0);
            qq[iu] = 0.0;
            EXPECT_NEAR((zp - zm) / 2e-6, 0.0, 1e-9);
        }
        for (rep = 0; rep < 5; ++rep) {
            double qp[64], qm[64], d;
            tc_random_q(&M5, &rng, qq, 0.3);
            memcpy(qp, qq, sizeof(double) * (size_t)nq); memcpy(qm, qq, sizeof(double) * (size_t)nq);
            qp[iu] += 1e-6; qm[iu] -= 1e-6;
            d = (fn_end(&M5, qp, 0) - fn_end(&M5, qm, 0)) / 2e-6;
            EXPECT_NEAR(d, 0.0, 1e-8); /* (FD roundoff ~2e-9) behind a TPC: exactly, at every q */
        }
        /* behind an SPC the cancellation holds at q = 0 only (to first order) */
        tc_model(&M5, 5, "TSTS", NULL, 0);
        memset(qq, 0, sizeof qq);
        mft_potential(&M5, &F, qq, gz, NULL);
        EXPECT_NEAR(gz[iu], 0.0, 1e-15);
        tc_random_q(&M5, &rng, qq, 0.3);
        {
            double qp[64], qm[64];
            memcpy(qp, qq, sizeof(double) * (size_t)nq); memcpy(qm, qq, sizeof(double) * (size_t)nq);
            qp[iu] += 1e-6; qm[iu] -= 1e-6;
            dz_spc = (fn_end(&M5, qp, 0) - fn_end(&M5, qm, 0)) / 2e-6;
        }
        printf("   dPz/du_{N-1}: TPC last interface 0 at q = 0 and at random q; SPC last interface 0 at q = 0, %.3e at a random q\n",
               dz_spc);
        EXPECT_TRUE(fabs(dz_spc) > 1e-6);
    }
    tc_chain = MFT_CHAIN_DEFAULT;
}

/* The connector's contact gap w_d (Eq. 20, soft-min) read back from its
 * residual row: with the multiplier 0 the row is phi(w, 0) = sqrt(w^2 + eps^2)
 * - w, so w = (eps^2 - r^2) / (2 r). */
static double contact_gap(const mft_model *M, const double *q, int j)
{
    static double x[NXMAX], r[NXMAX];
    int n = mft_model_nx(M, MFT_CONTROL_FORCE), k = M->nq + M->nmu + 2 * M->N + j;
    double v;
    memset(x, 0, sizeof x);
    memcpy(x, q, sizeof(double) * (size_t)M->nq);
    mft_residual(M, NULL, x, r, NULL);
    (void)n;
    v = r[k];
    return (M->eps * M->eps - v * v) / (2.0 * v);
}

/* docs/MODEL.md §3: m <= w_d <= m + tau ln n over the n distinct ends, equal
 * to m where the ends tie, tau ln n above it when one end lies far below the
 * others (the most restrictive end may penetrate by up to tau ln n). */
static void test_softmin_direction(void)
{
    static const struct { const char *con, *hand; int form, nend; } cs[4] = {
        {"S", "ss", MFT_CONFORM_EQ15, 2}, {"T", "ss", MFT_CONFORM_EQ15, 3},
        {"S", "ss", MFT_CONFORM_FACES, 3}, {"T", "ss", MFT_CONFORM_FACES, 4}};
    mft_test_rng rng = {1357};
    int c, rep;
    TEST_SECTION("docs/MODEL.md §3: the connector gap lies between the min of its ends and tau ln n above it");
    for (c = 0; c < 4; ++c) {
        mft_model M;
        double q[4 * MFT_MAX_MODULES], w[4], m, wd, worst_lo = 0.0, worst_hi = 0.0;
        int np, i;
        char buf[200];
        tc_conform = cs[c].form;
        tc_model(&M, 2, cs[c].con, cs[c].hand, 0);
        tc_conform = MFT_CONFORM_DEFAULT;
        /* ties: q = 0 except gamma -> every end equals gamma */
        memset(q, 0, sizeof q);
        q[6] = 0.01;
        EXPECT_NEAR(contact_gap(&M, q, 0), 0.01, 1e-12);
        /* one end far below the others: module k (0) closes its face top
         * (TPC pair 2 behind a whole face) or module n (1) tilts (SPC end) */
        memset(q, 0, sizeof q);
        q[6] = 0.01;
        if (cs[c].con[0] == 'S') q[4] = 0.05; else q[1] = cs[c].form == MFT_CONFORM_FACES ? -0.05 : 0.0;
        if (cs[c].con[0] == 'T' && cs[c].form == MFT_CONFORM_EQ15) q[4] = -0.05;
        np = mft_connector_elongations(&M, q, 0, w);
        m = w[0];
        for (i = 1; i < 2 * np; ++i) m = fmin(m, w[i]);
        wd = contact_gap(&M, q, 0);
        snprintf(buf, sizeof buf, "%s %s: one end %.3f mm below the rest: w_d - min = %.4e, tau ln %d = %.4e", cs[c].con,
                 cs[c].form == MFT_CONFORM_FACES ? "faces" : "Eq. 15", 0.01 - m, wd - m, cs[c].nend, M.eps * log((double)cs[c].nend));
        printf("   %s\n", buf);
        mft_test_record_(fabs(wd - m - M.eps * log((double)cs[c].nend)) < 1e-9, __FILE__, __LINE__, buf);
        /* random states: always inside [min, min + tau ln n] */
        for (rep = 0; rep < 200; ++rep) {
            tc_random_q(&M, &rng, q, 0.02);
            q[6] = mft_test_uniform(&rng, -0.05, 0.05); /* near contact, where the soft-min acts */
            np = mft_connector_elongations(&M, q, 0, w);
            m = w[0];
            for (i = 1; i < 2 * np; ++i) m = fmin(m, w[i]);
            wd = contact_gap(&M, q, 0);
            worst_lo = fmin(worst_lo, wd - m);
            worst_hi = fmax(worst_hi, wd - m - M.eps * log((double)cs[c].nend));
        }
        printf("   random states: w_d - min >= %.1e, w_d - min - tau ln n <= %.1e\n", worst_lo, worst_hi);
        EXPECT_TRUE(worst_lo > -1e-11);
        EXPECT_TRUE(worst_hi < 1e-11);
    }
}

int main(void)
{
    printf("test_kinematics (mft %s)\n", mft_version());
    test_reference();
    test_hand_formulas();
    test_face_formulas();
    test_derivatives();
    test_potential_and_chain();
    test_model_notes();
    test_softmin_direction();
    printf("   worst gradient rel err %.2e, worst Hessian rel err %.2e (bound %.0e)\n", worst_grad, worst_hess, TOL);
    return mft_test_report();
}
