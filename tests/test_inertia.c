/* test_inertia.c - M(q) = mu int (dr/dq)^T (dr/dq) dA (SI Eq. 4) against one
 * built independently from central differences of the global node positions
 * (mft_global_nodes), for every handedness, both connector types and both
 * chain reconstructions (docs/MODEL.md §5, docs/DYNAMICS.md §1).
 *
 * Construction. Each element moves rigidly, so dr/dq_i at the material point
 * r0 (standard reference coordinates) is affine in r0: G_i [r0; 1]. Three
 * non-collinear nodes of the element fix G_i = [d1 d2 d3] P^-1 with
 * P = [p1 p2 p3; 1 1 1] (reference nodes) and d_k = FD of node k's global
 * position in q_i. Then M_ij = mu sum_e sum_ab (G_i^T G_j)_ab S_e,ab with S_e
 * the element's moment matrix (mft_element_moments: area, first and second
 * moments, the same closed form the library uses; its entries are checked
 * against the shoelace area here). T = 1/2 v^T M v and the inertia force
 * M a + c(q, v) at v = 0 are checked against the same matrix. The inertia
 * Jacobian (df/dq at fixed v, a and df/dv, mft_inertia_jacobian) is checked
 * against central differences of the force at random q, v, a. */
#include "mft.h"
#include "tests/mft_test.h"
#include "tests/test_common.h"

#define NQX (4 * MFT_MAX_MODULES)

static void inv3(const double A[9], double B[9])
{
    double d = A[0] * (A[4] * A[8] - A[5] * A[7]) - A[1] * (A[3] * A[8] - A[5] * A[6]) + A[2] * (A[3] * A[7] - A[4] * A[6]);
    B[0] = (A[4] * A[8] - A[5] * A[7]) / d; B[1] = (A[2] * A[7] - A[1] * A[8]) / d; B[2] = (A[1] * A[5] - A[2] * A[4]) / d;
    B[3] = (A[5] * A[6] - A[3] * A[8]) / d; B[4] = (A[0] * A[8] - A[2] * A[6]) / d; B[5] = (A[2] * A[3] - A[0] * A[5]) / d;
    B[6] = (A[3] * A[7] - A[4] * A[6]) / d; B[7] = (A[1] * A[6] - A[0] * A[7]) / d; B[8] = (A[0] * A[4] - A[1] * A[3]) / d;
}

/* M from FD of node positions; G[i][m][e] 2x3 */
static void mass_fd(const mft_model *M, const double *q, double mu, double *Mf)
{
    static double G[NQX][MFT_MAX_MODULES][2][6];
    static const int nodes[2][3] = {{MFT_NODE_A, MFT_NODE_B, MFT_NODE_D}, {MFT_NODE_E, MFT_NODE_F, MFT_NODE_G}};
    double S[2][9], Pi[2][9], h = 1e-6;
    int nq = M->nq, i, j, m, e, k, r, a, b;
    mft_element_moments(M, 1, S[0]);
    mft_element_moments(M, 2, S[1]);
    for (e = 0; e < 2; ++e) {
        double P[9];
        for (k = 0; k < 3; ++k) {
            P[0 * 3 + k] = M->node0[nodes[e][k]][0];
            P[1 * 3 + k] = M->node0[nodes[e][k]][1];
            P[2 * 3 + k] = 1.0;
        }
        inv3(P, Pi[e]);
    }
    for (i = 0; i < nq; ++i) {
        double qp[NQX], qm[NQX], Xp[MFT_MAX_MODULES * MFT_NODES * 2], Xm[MFT_MAX_MODULES * MFT_NODES * 2];
        memcpy(qp, q, sizeof(double) * (size_t)nq); memcpy(qm, q, sizeof(double) * (size_t)nq);
        qp[i] += h; qm[i] -= h;
        mft_global_nodes(M, qp, Xp);
        mft_global_nodes(M, qm, Xm);
        for (m = 0; m < M->N; ++m)
            for (e = 0; e < 2; ++e)
                for (r = 0; r < 2; ++r)
                    for (b = 0; b < 3; ++b) {
                        double s = 0.0;
                        for (k = 0; k < 3; ++k) {
                            int id = (m * MFT_NODES + nodes[e][k]) * 2 + r;
                            s += (Xp[id] - Xm[id]) / (2 * h) * Pi[e][k * 3 + b];
                        }
                        G[i][m][e][r * 3 + b] = s;
                    }
    }
    for (i = 0; i < nq; ++i)
        for (j = 0; j < nq; ++j) {
            double s = 0.0;
            for (m = 0; m < M->N; ++m)
                for (e = 0; e < 2; ++e)
                    for (a = 0; a < 3; ++a)
                        for (b = 0; b < 3; ++b) {
                            double gg = G[i][m][e][a] * G[j][m][e][b] + G[i][m][e][3 + a] * G[j][m][e][3 + b];
                            s += gg * S[e][a * 3 + b];
                        }
            Mf[i * nq + j] = mu * s;
        }
}

/* Jq, Jv of mft_inertia_jacobian against central differences of
 * mft_inertia_force in q (v, a fixed) and in v; err[0], err[1]: max
 * |J - J_fd| / max |J_fd|. Ja, Jf: nq*nq scratch. */
static void jac_check(const mft_model *M, const double *q, const double *v, const double *a, double mu, double *Ja,
                      double *Jf, double err[2])
{
    static double Jv[NQX * NQX];
    double qp[NQX], fp[NQX], fm[NQX];
    int nq = M->nq, i, k, w;
    mft_inertia_jacobian(M, q, v, a, mu, Ja, Jv, NULL);
    for (w = 0; w < 2; ++w) {
        double scale = 0.0, e = 0.0;
        const double *J = w == 0 ? Ja : Jv;
        for (k = 0; k < nq; ++k) {
            double d = 1e-6 * (1.0 + fabs(w == 0 ? q[k] : v[k]));
            memcpy(qp, w == 0 ? q : v, sizeof(double) * (size_t)nq);
            qp[k] += d;
            mft_inertia_force(M, w == 0 ? qp : q, w == 0 ? v : qp, a, mu, fp, NULL);
            qp[k] -= 2.0 * d;
            mft_inertia_force(M, w == 0 ? qp : q, w == 0 ? v : qp, a, mu, fm, NULL);
            for (i = 0; i < nq; ++i) Jf[i * nq + k] = (fp[i] - fm[i]) / (2.0 * d);
        }
        for (i = 0; i < nq * nq; ++i) scale = fmax(scale, fabs(Jf[i]));
        for (i = 0; i < nq * nq; ++i) e = fmax(e, fabs(J[i] - Jf[i]));
        err[w] = scale > 0.0 ? e / scale : e;
    }
}

int main(void)
{
    static const char *hands[4][2] = {{"ssss", "standard"}, {"mmmm", "mirrored in s"}, {"zzzz", "mirrored in z"},
                                      {"szmz", "mixed s/m/z"}};
    static const char *cons[3] = {"SSS", "TTT", "STS"};
    static double Ma[NQX * NQX], Mf[NQX * NQX];
    mft_test_rng rng = {2026};
    double mu = 1.0, worst = 0.0;
    int h, c, ch, rep, i, j;
    printf("test_inertia (mft %s)\n", mft_version());
    TEST_SECTION("element moments: area of the reference polygons");
    {
        mft_model M;
        double S[9];
        tc_model(&M, 2, NULL, NULL, 0);
        mft_element_moments(&M, 1, S);
        EXPECT_NEAR(S[8], M.l * (M.H + M.H1) / 2.0, 1e-12); /* trapezoid A-B-C-D */
        mft_element_moments(&M, 2, S);
        EXPECT_NEAR(S[8], M.l * M.H2 / 2.0, 1e-12); /* triangle E-F-G */
    }
    TEST_SECTION("M(q), T and the inertia force against FD of the node positions, every handedness x connector x chain");
    for (ch = 0; ch < 2; ++ch)
        for (h = 0; h < 4; ++h)
            for (c = 0; c < 3; ++c)
                for (rep = 0; rep < 2; ++rep) {
                    mft_model M;
                    double q[NQX], v[NQX], f[NQX], a[NQX], scale = 0.0, err = 0.0, T, Tf = 0.0, ferr = 0.0;
                    int nq;
                    char buf[256];
                    tc_chain = ch == 0 ? MFT_CHAIN_CLAMPED : MFT_CHAIN_LITERAL;
                    tc_model(&M, 4, cons[c], hands[h][0], 0);
                    tc_chain = MFT_CHAIN_DEFAULT;
                    nq = M.nq;
                    tc_random_q(&M, &rng, q, 0.4);
                    for (i = 0; i < nq; ++i) v[i] = mft_test_uniform(&rng, -1.0, 1.0);
                    mft_mass_matrix(&M, q, mu, Ma, NULL, NULL);
                    mass_fd(&M, q, mu, Mf);
                    for (i = 0; i < nq * nq; ++i) scale = fmax(scale, fabs(Mf[i]));
                    for (i = 0; i < nq * nq; ++i) err = fmax(err, fabs(Ma[i] - Mf[i]));
                    err /= scale;
                    worst = fmax(worst, err);
                    snprintf(buf, sizeof buf, "%s chain, %s, %s: max |M - M_fd| / max|M_fd| = %.2e",
                             ch == 0 ? "clamped" : "literal", hands[h][1], cons[c], err);
                    mft_test_record_(err < 1e-7, __FILE__, __LINE__, buf);
                    if (mft_kinetic_energy(&M, q, v, mu, &T, NULL) != MFT_OK) T = 0.0 * HUGE_VAL;
                    for (i = 0; i < nq; ++i)
                        for (j = 0; j < nq; ++j) Tf += 0.5 * v[i] * Mf[i * nq + j] * v[j];
                    snprintf(buf, sizeof buf, "  T = %.10g vs 1/2 v^T M_fd v = %.10g", T, Tf);
                    mft_test_record_(fabs(T - Tf) <= 1e-7 * fabs(Tf), __FILE__, __LINE__, buf);
                    /* inertia force at v = 0 is M a */
                    memset(v, 0, sizeof v);
                    for (i = 0; i < nq; ++i) a[i] = mft_test_uniform(&rng, -1.0, 1.0);
                    mft_inertia_force(&M, q, v, a, mu, f, NULL);
                    for (i = 0; i < nq; ++i) {
                        double s = 0.0;
                        for (j = 0; j < nq; ++j) s += Mf[i * nq + j] * a[j];
                        ferr = fmax(ferr, fabs(f[i] - s) / scale);
                    }
                    snprintf(buf, sizeof buf, "  inertia force at v = 0 vs M_fd a: %.2e", ferr);
                    mft_test_record_(ferr < 1e-6, __FILE__, __LINE__, buf);
                }
    printf("   worst relative error of M: %.2e\n", worst);
    TEST_SECTION("inertia Jacobian df/dq, df/dv against central differences of the force, every handedness x connector x chain");
    worst = 0.0;
    for (ch = 0; ch < 2; ++ch)
        for (h = 0; h < 4; ++h)
            for (c = 0; c < 3; ++c) {
                mft_model M;
                double q[NQX], v[NQX], a[NQX], ej[2];
                char buf[256];
                tc_chain = ch == 0 ? MFT_CHAIN_CLAMPED : MFT_CHAIN_LITERAL;
                tc_model(&M, 4, cons[c], hands[h][0], 0);
                tc_chain = MFT_CHAIN_DEFAULT;
                tc_random_q(&M, &rng, q, 0.4);
                for (i = 0; i < M.nq; ++i) v[i] = mft_test_uniform(&rng, -1.0, 1.0);
                for (i = 0; i < M.nq; ++i) a[i] = mft_test_uniform(&rng, -1.0, 1.0);
                jac_check(&M, q, v, a, mu, Ma, Mf, ej);
                worst = fmax(worst, fmax(ej[0], ej[1]));
                snprintf(buf, sizeof buf, "%s chain, %s, %s: df/dq %.2e, df/dv %.2e (relative to max |J_fd|)",
                         ch == 0 ? "clamped" : "literal", hands[h][1], cons[c], ej[0], ej[1]);
                mft_test_record_(ej[0] < 1e-6 && ej[1] < 1e-6, __FILE__, __LINE__, buf);
            }
    printf("   worst relative error of the inertia Jacobian: %.2e\n", worst);
    TEST_SECTION("inertia Jacobian: bad input");
    {
        mft_model M;
        double q[NQX];
        tc_model(&M, 2, NULL, NULL, 0);
        memset(q, 0, sizeof q);
        EXPECT_EQ_INT(mft_inertia_jacobian(NULL, q, NULL, NULL, 0.0, Ma, NULL, NULL), MFT_ERR_ARG);
        EXPECT_EQ_INT(mft_inertia_jacobian(&M, q, NULL, NULL, -1.0, Ma, NULL, NULL), MFT_ERR_ARG);
        q[1] = 0.0 * HUGE_VAL;
        EXPECT_EQ_INT(mft_inertia_jacobian(&M, q, NULL, NULL, 0.0, Ma, NULL, NULL), MFT_ERR_NONFINITE);
    }
    return mft_test_report();
}
