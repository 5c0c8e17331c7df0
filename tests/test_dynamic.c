/* tests/test_dynamic.c - inertia and the implicit time integrator (issue 3).
 * Build: cc -std=c99 -O2 -I. tests/test_dynamic.c -o test_dynamic -lm */
#define MFT_IMPLEMENTATION
#include "mft.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int g_pass = 0, g_fail = 0;
static void check(int ok, const char *what, double got, double lim)
{
    if (ok) ++g_pass; else ++g_fail;
    printf("%s %-58s %.3e (limit %.1e)\n", ok ? "PASS" : "FAIL", what, got, lim);
}

/* fixed-seed LCG in [-1, 1] */
static unsigned long g_seed = 12345UL;
static double urand(void)
{
    g_seed = (g_seed * 1103515245UL + 12345UL) & 0x7fffffffUL;
    return 2.0 * (double)g_seed / 2147483647.0 - 1.0;
}

static void model3(mft_model *M, int mirrored)
{
    mft_config c = mft_config_default();
    c.n_modules = 3;
    c.connector[0] = MFT_CON_SPC;
    c.connector[1] = MFT_CON_TPC;
    if (mirrored) c.hand[1] = MFT_HAND_MIRRORED;
    if (mft_model_init(M, &c, NULL, 0) != MFT_OK) { printf("model init failed\n"); exit(2); }
}

static void random_q(const mft_model *M, double *q, double s)
{
    int i;
    for (i = 0; i < M->nq; ++i) q[i] = s * urand();
}

/* The affine map r = G [r0; 1] of element e of module m, recovered from three
 * global nodes of mft_global_nodes (independent of the inertia code). */
static void affine_from_nodes(const mft_model *M, const double *X, int m, int e, double G[6])
{
    int n0 = e == 1 ? MFT_NODE_A : MFT_NODE_E, n1 = e == 1 ? MFT_NODE_B : MFT_NODE_F,
        n2 = e == 1 ? MFT_NODE_D : MFT_NODE_G, r;
    const double *p0 = M->node0[n0], *p1 = M->node0[n1], *p2 = M->node0[n2];
    double a = p1[0] - p0[0], b = p2[0] - p0[0], c = p1[1] - p0[1], d = p2[1] - p0[1], det = a * d - b * c;
    for (r = 0; r < 2; ++r) {
        double x0 = X[(m * 7 + n0) * 2 + r], d1 = X[(m * 7 + n1) * 2 + r] - x0, d2 = X[(m * 7 + n2) * 2 + r] - x0;
        /* [gz gs] [a b; c d] = [d1 d2] */
        double gz = (d1 * d - d2 * c) / det, gs = (d2 * a - d1 * b) / det;
        G[3 * r + 0] = gz; G[3 * r + 1] = gs; G[3 * r + 2] = x0 - gz * p0[0] - gs * p0[1];
    }
}

/* Radon's 7-point degree-5 rule on a triangle: sum_k w_k f(x_k) * area. */
static int tri_rule(const double P[3][2], double pts[7][2], double w[7])
{
    double s15 = sqrt(15.0), a1 = (6.0 - s15) / 21.0, a2 = (6.0 + s15) / 21.0;
    double w1 = (155.0 - s15) / 1200.0, w2 = (155.0 + s15) / 1200.0, bc[7][3];
    double area = 0.5 * fabs((P[1][0] - P[0][0]) * (P[2][1] - P[0][1]) - (P[2][0] - P[0][0]) * (P[1][1] - P[0][1]));
    int k, i;
    bc[0][0] = bc[0][1] = bc[0][2] = 1.0 / 3.0; w[0] = 9.0 / 40.0;
    for (k = 0; k < 3; ++k) {
        bc[1 + k][0] = bc[1 + k][1] = bc[1 + k][2] = a1; bc[1 + k][k] = 1.0 - 2.0 * a1; w[1 + k] = w1;
        bc[4 + k][0] = bc[4 + k][1] = bc[4 + k][2] = a2; bc[4 + k][k] = 1.0 - 2.0 * a2; w[4 + k] = w2;
    }
    for (k = 0; k < 7; ++k) {
        for (i = 0; i < 2; ++i) pts[k][i] = bc[k][0] * P[0][i] + bc[k][1] * P[1][i] + bc[k][2] * P[2][i];
        w[k] *= area;
    }
    return 7;
}

/* M by quadrature: dr/dq_i from central differences of the global nodes,
 * integrated over the triangulated element polygons (each subdivided 4x). */
static void mass_by_quadrature(const mft_model *M, const double *q, double mu, double *Mq)
{
    int nq = M->nq, nn = M->N * 14, i, j, m, e;
    double *X = (double *)malloc(sizeof(double) * (size_t)nn * 2), *dG = (double *)malloc(sizeof(double) * (size_t)nq * 6 * 2 * M->N);
    double *qq = (double *)malloc(sizeof(double) * (size_t)nq), hstep = 1e-6;
    memcpy(qq, q, sizeof(double) * (size_t)nq);
    for (i = 0; i < nq; ++i) {
        double Gp[6], Gm[6];
        for (m = 0; m < M->N; ++m)
            for (e = 1; e <= 2; ++e) {
                int r;
                qq[i] = q[i] + hstep; mft_global_nodes(M, qq, X); affine_from_nodes(M, X, m, e, Gp);
                qq[i] = q[i] - hstep; mft_global_nodes(M, qq, X); affine_from_nodes(M, X, m, e, Gm);
                qq[i] = q[i];
                for (r = 0; r < 6; ++r) dG[((i * M->N + m) * 2 + (e - 1)) * 6 + r] = (Gp[r] - Gm[r]) / (2.0 * hstep);
            }
    }
    memset(Mq, 0, sizeof(double) * (size_t)nq * nq);
    for (m = 0; m < M->N; ++m)
        for (e = 1; e <= 2; ++e) {
            /* triangles of the polygon: A-B-C, A-C-D (element 1), E-F-G (element 2) */
            double tris[2][3][2];
            int nt = e == 1 ? 2 : 1, t, s;
            static const int t1[2][3] = {{MFT_NODE_A, MFT_NODE_B, MFT_NODE_C}, {MFT_NODE_A, MFT_NODE_C, MFT_NODE_D}};
            static const int t2[3] = {MFT_NODE_E, MFT_NODE_F, MFT_NODE_G};
            for (t = 0; t < nt; ++t)
                for (s = 0; s < 3; ++s) {
                    int nd = e == 1 ? t1[t][s] : t2[s];
                    tris[t][s][0] = M->node0[nd][0]; tris[t][s][1] = M->node0[nd][1];
                }
            for (t = 0; t < nt; ++t) {
                /* 4-fold midpoint subdivision */
                double mid[3][2], sub[4][3][2];
                int k, c;
                for (k = 0; k < 3; ++k)
                    for (c = 0; c < 2; ++c) mid[k][c] = 0.5 * (tris[t][k][c] + tris[t][(k + 1) % 3][c]);
                for (c = 0; c < 2; ++c) {
                    sub[0][0][c] = tris[t][0][c]; sub[0][1][c] = mid[0][c]; sub[0][2][c] = mid[2][c];
                    sub[1][0][c] = mid[0][c]; sub[1][1][c] = tris[t][1][c]; sub[1][2][c] = mid[1][c];
                    sub[2][0][c] = mid[2][c]; sub[2][1][c] = mid[1][c]; sub[2][2][c] = tris[t][2][c];
                    sub[3][0][c] = mid[0][c]; sub[3][1][c] = mid[1][c]; sub[3][2][c] = mid[2][c];
                }
                for (s = 0; s < 4; ++s) {
                    double pts[7][2], w[7];
                    int np = tri_rule((const double (*)[2])sub[s], pts, w), p;
                    for (p = 0; p < np; ++p)
                        for (i = 0; i < nq; ++i) {
                            const double *Gi = &dG[((i * M->N + m) * 2 + (e - 1)) * 6];
                            double ri[2];
                            ri[0] = Gi[0] * pts[p][0] + Gi[1] * pts[p][1] + Gi[2];
                            ri[1] = Gi[3] * pts[p][0] + Gi[4] * pts[p][1] + Gi[5];
                            for (j = 0; j < nq; ++j) {
                                const double *Gj = &dG[((j * M->N + m) * 2 + (e - 1)) * 6];
                                double rj0 = Gj[0] * pts[p][0] + Gj[1] * pts[p][1] + Gj[2];
                                double rj1 = Gj[3] * pts[p][0] + Gj[4] * pts[p][1] + Gj[5];
                                Mq[i * nq + j] += mu * w[p] * (ri[0] * rj0 + ri[1] * rj1);
                            }
                        }
                }
            }
        }
    free(X); free(dG); free(qq);
}

static double maxabs(const double *a, int n)
{
    double m = 0.0;
    int i;
    for (i = 0; i < n; ++i) if (fabs(a[i]) > m) m = fabs(a[i]);
    return m;
}

static void test_mass(void)
{
    mft_model M;
    double q[64], Mq[64 * 64], Mr[64 * 64], *dM, S[9];
    int nq, i, j, k, trial, mir;
    double mu = 1.0;
    /* moments of the element polygons: total area l*H, element 2 = l*H2/2 */
    model3(&M, 0);
    mft_element_moments(&M, 1, S);
    {
        double S2[9];
        mft_element_moments(&M, 2, S2);
        check(fabs(S[8] + S2[8] - M.l * M.H) < 1e-12 * M.l * M.H, "element areas sum to l*H", fabs(S[8] + S2[8] - M.l * M.H), 1e-12 * M.l * M.H);
        /* first moment of the whole rectangle about z: l^2 H / 2; second: l^3 H / 3 */
        check(fabs(S[2] + S2[2] - 0.5 * M.l * M.l * M.H) < 1e-12 * M.l * M.l * M.H, "first moment int z dA = l^2 H/2", fabs(S[2] + S2[2] - 0.5 * M.l * M.l * M.H), 1e-12 * M.l * M.l * M.H);
        check(fabs(S[4] + S2[4] - M.l * M.H * M.H * M.H / 3.0) < 1e-12 * M.l * M.H * M.H * M.H, "second moment int s^2 dA = l H^3/3", fabs(S[4] + S2[4] - M.l * M.H * M.H * M.H / 3.0), 1e-12 * M.l * M.H * M.H * M.H);
    }
    for (mir = 0; mir <= 1; ++mir)
        for (trial = 0; trial < 2; ++trial) {
            double err, sc, e2;
            char what[128];
            model3(&M, mir);
            nq = M.nq;
            random_q(&M, q, 0.3);
            mft_mass_matrix(&M, q, mu, Mq, NULL);
            mass_by_quadrature(&M, q, mu, Mr);
            sc = maxabs(Mr, nq * nq);
            for (i = 0; i < nq * nq; ++i) Mr[i] -= Mq[i];
            err = maxabs(Mr, nq * nq) / sc;
            sprintf(what, "M(q) vs quadrature over the polygons (%s, q #%d)", mir ? "mirrored" : "standard", trial);
            check(err < 1e-7, what, err, 1e-7);
            /* symmetric, positive semi-definite */
            e2 = 0.0;
            for (i = 0; i < nq; ++i) for (j = 0; j < nq; ++j) if (fabs(Mq[i * nq + j] - Mq[j * nq + i]) > e2) e2 = fabs(Mq[i * nq + j] - Mq[j * nq + i]);
            check(e2 <= 1e-14 * sc, "M symmetric", e2, 1e-14 * sc);
        }
    /* dM/dq vs central differences */
    model3(&M, 1);
    nq = M.nq;
    random_q(&M, q, 0.3);
    dM = (double *)malloc(sizeof(double) * (size_t)nq * nq * nq);
    mft_mass_matrix(&M, q, mu, NULL, dM);
    {
        double err = 0.0, sc = 0.0, hs = 1e-6;
        for (k = 0; k < nq; ++k) {
            double qp[64], qm[64];
            memcpy(qp, q, sizeof q); memcpy(qm, q, sizeof q);
            qp[k] += hs; qm[k] -= hs;
            mft_mass_matrix(&M, qp, mu, Mq, NULL);
            mft_mass_matrix(&M, qm, mu, Mr, NULL);
            for (i = 0; i < nq * nq; ++i) {
                double fd = (Mq[i] - Mr[i]) / (2.0 * hs), an = dM[(size_t)k * nq * nq + i];
                if (fabs(fd - an) > err) err = fabs(fd - an);
                if (fabs(an) > sc) sc = fabs(an);
            }
        }
        check(err / sc < 1e-7, "dM/dq vs central differences (relative)", err / sc, 1e-7);
    }
    /* Coriolis/centrifugal terms c(q,v) (from d2r/dq2) vs the Christoffel form
     * from dM: c_i = sum_jk (dM_ij/dq_k - 1/2 dM_jk/dq_i) v_j v_k; T = 1/2 v^T M v */
    {
        double v[64], f[64], c2[64], T, Tr = 0.0, err = 0.0, sc = 0.0;
        for (i = 0; i < nq; ++i) v[i] = urand();
        mft_inertia_force(&M, q, v, NULL, mu, f);
        for (i = 0; i < nq; ++i) {
            c2[i] = 0.0;
            for (j = 0; j < nq; ++j)
                for (k = 0; k < nq; ++k)
                    c2[i] += (dM[((size_t)k * nq + i) * nq + j] - 0.5 * dM[((size_t)i * nq + j) * nq + k]) * v[j] * v[k];
            if (fabs(c2[i] - f[i]) > err) err = fabs(c2[i] - f[i]);
            if (fabs(c2[i]) > sc) sc = fabs(c2[i]);
        }
        check(err / sc < 1e-12, "c(q,v) from d2r/dq2 equals the Christoffel form", err / sc, 1e-12);
        mft_mass_matrix(&M, q, mu, Mq, NULL);
        for (i = 0; i < nq; ++i) for (j = 0; j < nq; ++j) Tr += 0.5 * v[i] * Mq[i * nq + j] * v[j];
        T = mft_kinetic_energy(&M, q, v, mu);
        check(fabs(T - Tr) < 1e-12 * Tr, "kinetic energy = 1/2 v^T M v", fabs(T - Tr) / Tr, 1e-12);
        /* M a part */
        {
            double a[64], fa[64], e3 = 0.0, s3 = 0.0;
            for (i = 0; i < nq; ++i) a[i] = urand();
            mft_inertia_force(&M, q, NULL, a, mu, fa);
            for (i = 0; i < nq; ++i) {
                double s = 0.0;
                for (j = 0; j < nq; ++j) s += Mq[i * nq + j] * a[j];
                if (fabs(s - fa[i]) > e3) e3 = fabs(s - fa[i]);
                if (fabs(s) > s3) s3 = fabs(s);
            }
            check(e3 / s3 < 1e-12, "inertia force with v = 0 is M a", e3 / s3, 1e-12);
        }
    }
    free(dM);
}

int main(void)
{
    test_mass();
    printf("%d passed, %d failed\n", g_pass, g_fail);
    return g_fail ? 1 : 0;
}
