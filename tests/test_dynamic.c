/* tests/test_dynamic.c - inertia and the implicit time integrator.
 * Build: cc -std=c99 -O2 -I. tests/test_dynamic.c -o test_dynamic -lm */
#include "mft.h"
#include "tests/mft_test.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* each check prints what it measured and its limit (mft_test.h records it) */
#define check(ok, what, got, lim) \
    EXPECT_MSG(ok, "%-58s %.3e (limit %.1e)", what, (double)(got), (double)(lim))

/* fixed-seed uniform numbers in [-1, 1) */
static mft_test_rng g_rng = {12345ULL};
static double urand(void) { return mft_test_uniform(&g_rng, -1.0, 1.0); }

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
            mft_mass_matrix(&M, q, mu, Mq, NULL, NULL);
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
    mft_mass_matrix(&M, q, mu, NULL, dM, NULL);
    {
        double err = 0.0, sc = 0.0, hs = 1e-6;
        for (k = 0; k < nq; ++k) {
            double qp[64], qm[64];
            memcpy(qp, q, sizeof q); memcpy(qm, q, sizeof q);
            qp[k] += hs; qm[k] -= hs;
            mft_mass_matrix(&M, qp, mu, Mq, NULL, NULL);
            mft_mass_matrix(&M, qm, mu, Mr, NULL, NULL);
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
        mft_inertia_force(&M, q, v, NULL, mu, f, NULL);
        for (i = 0; i < nq; ++i) {
            c2[i] = 0.0;
            for (j = 0; j < nq; ++j)
                for (k = 0; k < nq; ++k)
                    c2[i] += (dM[((size_t)k * nq + i) * nq + j] - 0.5 * dM[((size_t)i * nq + j) * nq + k]) * v[j] * v[k];
            if (fabs(c2[i] - f[i]) > err) err = fabs(c2[i] - f[i]);
            if (fabs(c2[i]) > sc) sc = fabs(c2[i]);
        }
        check(err / sc < 1e-12, "c(q,v) from d2r/dq2 equals the Christoffel form", err / sc, 1e-12);
        mft_mass_matrix(&M, q, mu, Mq, NULL, NULL);
        for (i = 0; i < nq; ++i) for (j = 0; j < nq; ++j) Tr += 0.5 * v[i] * Mq[i * nq + j] * v[j];
        if (mft_kinetic_energy(&M, q, v, mu, &T, NULL) != MFT_OK) T = 0.0 * HUGE_VAL;
        check(fabs(T - Tr) < 1e-12 * Tr, "kinetic energy = 1/2 v^T M v", fabs(T - Tr) / Tr, 1e-12);
        /* M a part */
        {
            double a[64], fa[64], e3 = 0.0, s3 = 0.0;
            for (i = 0; i < nq; ++i) a[i] = urand();
            mft_inertia_force(&M, q, NULL, a, mu, fa, NULL);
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


/* Static equilibrium of the 3-module MFT at Fz = F, reached in steps of 0.1 N. */
static void static_state(const mft_model *M, double F, double *x)
{
    mft_solve_info inf;
    mft_load ld;
    int i, n = (int)ceil(F / 0.1 - 1e-9);
    memset(&ld, 0, sizeof ld);
    mft_reference(M, MFT_CONTROL_FORCE, x, &inf);
    for (i = 1; i <= n; ++i) {
        ld.Fz = F * i / n;
        if (mft_newton(M, &ld, x, NULL, &inf, NULL) != MFT_OK) printf("static solve failed at %g N\n", ld.Fz);
    }
}

/* Free oscillation: start at rest from the equilibrium at 0.9 N, then hold the
 * end force at 1.0 N (a dead load, so T + Pi_int - W is conserved). At zero
 * load every fold of this MFT rests exactly on its contact (w = 0, lambda ~ 0)
 * and any motion is a sequence of impacts, so the load keeps every contact
 * either clearly open or clearly pressed during the oscillation. */
static void test_energy(void)
{
    mft_model M;
    mft_dyn_opts o = mft_dyn_opts_default();
    mft_dyn_history h;
    double x[128], tmax = 0.0, dev = 0.0, e0, drift;
    int i, st, nsteps = 2000, ncross = 0;
    model3(&M, 0);
    static_state(&M, 0.9, x);
    o.t_end = 8.0; o.n_out = nsteps; o.rho_inf = 1.0; o.mu = 1e-3; o.x0 = x;
    o.load_start.Fz = o.load_end.Fz = 1.0;
    mft_dyn_history_alloc(&h, &M, MFT_CONTROL_FORCE, nsteps + 1);
    st = mft_dynamic(&M, &o, &h, NULL);
    check(st == MFT_OK && h.count == nsteps + 1, "free oscillation: run completes", (double)st, 0.0);
    e0 = h.rec[0].balance;
    for (i = 1; i < h.count; ++i) {
        if (fabs(h.rec[i].balance - e0) > dev) dev = fabs(h.rec[i].balance - e0);
        if (h.rec[i].kinetic > tmax) tmax = h.rec[i].kinetic;
        if ((h.rec[i].v[MFT_NODE_A + 1] > 0.0) != (h.rec[i - 1].v[MFT_NODE_A + 1] > 0.0)) ++ncross;
    }
    drift = fabs(h.rec[h.count - 1].balance - e0);
    printf("     oscillation: %d sign changes of dphi1_0/dt over 8 s, max kinetic %.3e N mm, h = %.1e s\n", ncross, tmax, 8.0 / nsteps);
    /* trapezoidal rule (rho_inf = 1): the energy error is bounded, O((omega h)^2)
     * per oscillation and does not drift; 1e-3 of the oscillation energy */
    check(ncross >= 20, "free oscillation: at least 10 periods", (double)ncross, 20.0);
    check(dev < 1e-3 * tmax, "free oscillation: |E(t) - E(0)| / max T over 8 s", dev / tmax, 1e-3);
    check(drift < 1e-3 * tmax, "free oscillation: energy drift at the end / max T", drift / tmax, 1e-3);
    mft_dyn_history_free(&h);
}

/* Second order: a smooth forced response (equilibrium at 1.0 N, then F = 1.0
 * + 0.5 t for 0.5 s), solved with h, h/2, h/4 and compared with h/32. */
static void run_fixed(const mft_model *M, const double *x0, double h, double rho, double *qend)
{
    mft_dyn_opts o = mft_dyn_opts_default();
    mft_dyn_history hist;
    int n = (int)floor(0.5 / h + 0.5), st;
    o.t_end = 0.5; o.n_out = 1; o.h_max = h; o.rho_inf = rho; o.mu = 1e-3; o.x0 = x0;
    o.load_start.Fz = 1.0; o.load_end.Fz = 1.25;
    o.newton.tol_res = 1e-12; o.newton.tol_step = 1e-12;
    mft_dyn_history_alloc(&hist, M, MFT_CONTROL_FORCE, 2);
    st = mft_dynamic(M, &o, &hist, NULL);
    if (st != MFT_OK || hist.rec[1].halvings) printf("     run h=%g: status %d, halvings %d\n", h, st, hist.rec[1].halvings);
    (void)n;
    memcpy(qend, hist.rec[1].x, sizeof(double) * (size_t)M->nq);
    mft_dyn_history_free(&hist);
}

static void test_order(void)
{
    mft_model M;
    double x[128], qr[64], q1[64], q2[64], q3[64], e1 = 0, e2 = 0, e3 = 0, h = 0.01;
    int i, k;
    double rhos[2] = {1.0, 0.6};
    model3(&M, 0);
    static_state(&M, 1.0, x);
    for (k = 0; k < 2; ++k) {
        char what[128];
        e1 = e2 = e3 = 0.0;
        run_fixed(&M, x, h / 32.0, rhos[k], qr);
        run_fixed(&M, x, h, rhos[k], q1);
        run_fixed(&M, x, h / 2.0, rhos[k], q2);
        run_fixed(&M, x, h / 4.0, rhos[k], q3);
        for (i = 0; i < M.nq; ++i) {
            if (fabs(q1[i] - qr[i]) > e1) e1 = fabs(q1[i] - qr[i]);
            if (fabs(q2[i] - qr[i]) > e2) e2 = fabs(q2[i] - qr[i]);
            if (fabs(q3[i] - qr[i]) > e3) e3 = fabs(q3[i] - qr[i]);
        }
        printf("     rho_inf %.1f: error at t = 0.5 s: h %.3e, h/2 %.3e, h/4 %.3e\n", rhos[k], e1, e2, e3);
        /* the phase errors of several modes make single ratios wander around 4
         * (measured 3.3..4.9); the order over two halvings is the robust figure */
        sprintf(what, "second order (rho_inf %.1f): log2(e(h)/e(h/4))/2", rhos[k]);
        check(fabs(0.5 * log(e1 / e3) / log(2.0) - 2.0) < 0.2, what, 0.5 * log(e1 / e3) / log(2.0), 2.0);
    }
}

/* Slow loading approaches the quasi-static response: F = 0.8 t/t_ramp N on the
 * 3-module MFT (default mu: periods ~1 ms), end displacement at 0.8 N against
 * mft_quasistatic at the same force. */
static void test_quasistatic_limit(void)
{
    mft_model M;
    mft_qs_opts qo;
    mft_history qh;
    double uqs, dev[3], ramps[3] = {0.002, 0.02, 0.2};
    int k, st;
    model3(&M, 0);
    memset(&qo, 0, sizeof qo);
    qo.nsteps = 16;
    qo.load_end.Fz = 0.8;
    mft_history_alloc(&qh, &M, MFT_CONTROL_FORCE, qo.nsteps + 1);
    st = mft_quasistatic(&M, &qo, &qh, NULL);
    uqs = qh.rec[qh.count - 1].end.uz;
    check(st == MFT_OK, "quasi-static reference sweep", (double)st, 0.0);
    for (k = 0; k < 3; ++k) {
        mft_dyn_opts o = mft_dyn_opts_default();
        mft_dyn_history h;
        o.t_end = ramps[k]; o.n_out = 1; o.h_max = ramps[k] / 400.0; o.rho_inf = 0.8;
        o.load_end.Fz = 0.8;
        mft_dyn_history_alloc(&h, &M, MFT_CONTROL_FORCE, 2);
        st = mft_dynamic(&M, &o, &h, NULL);
        dev[k] = fabs(h.rec[h.count - 1].end.uz - uqs);
        printf("     ramp 0 -> 0.8 N in %.3f s: status %d, uz %.6f (quasi-static %.6f), |diff| %.3e\n", ramps[k], st,
               h.rec[h.count - 1].end.uz, uqs, dev[k]);
        mft_dyn_history_free(&h);
    }
    check(dev[1] < 0.5 * dev[0] && dev[2] < 0.5 * dev[1], "slower ramps move closer to quasi-static", dev[2] / dev[0], 0.25);
    check(dev[2] < 1e-3 * fabs(uqs), "slowest ramp: |uz - uz_qs| / |uz_qs|", dev[2] / fabs(uqs), 1e-3);
    mft_history_free(&qh);
}

/* Fold damping: the same free oscillation with c = 1e-3 N s/mm^3 on every fold
 * loses mechanical energy, and T + Pi_int - W + D stays constant (D = the
 * dissipated energy, trapezoidal in time). */
static void test_damping(void)
{
    mft_model M;
    mft_dyn_opts o = mft_dyn_opts_default();
    mft_dyn_history h;
    double x[128], dev = 0.0, e0;
    int i, st, nsteps = 1000;
    model3(&M, 0);
    static_state(&M, 0.9, x);
    o.t_end = 4.0; o.n_out = nsteps; o.rho_inf = 1.0; o.mu = 1e-3; o.x0 = x;
    o.load_start.Fz = o.load_end.Fz = 1.0;
    for (i = 0; i < M.N; ++i) { o.c_helic[i] = 1e-3; o.c_circ[i] = 1e-3; }
    mft_dyn_history_alloc(&h, &M, MFT_CONTROL_FORCE, nsteps + 1);
    st = mft_dynamic(&M, &o, &h, NULL);
    e0 = h.rec[0].balance;
    for (i = 1; i < h.count; ++i) if (fabs(h.rec[i].balance - e0) > dev) dev = fabs(h.rec[i].balance - e0);
    printf("     damped: dissipated %.3e N mm by t = 4 s, kinetic energy at the end %.3e N mm\n", h.rec[h.count - 1].dissipated, h.rec[h.count - 1].kinetic);
    check(st == MFT_OK && h.rec[h.count - 1].dissipated > 0.0, "fold damping dissipates energy", h.rec[h.count - 1].dissipated, 0.0);
    check(dev < 1e-2 * h.rec[h.count - 1].dissipated, "damped: |balance(t) - balance(0)| / dissipated", dev / h.rec[h.count - 1].dissipated, 1e-2);
    mft_dyn_history_free(&h);
}

/* A fast ramp through contact closures: every impact is booked as dissipated
 * energy, so the balance stays at its initial value; and the error path: a
 * run whose steps cannot converge stops with a status and keeps its history.
 * The ramp runs on the default four-module tube (SPC-TPC-SPC): on the
 * three-module one the face gaps (the default connector form) close no
 * contact in this ramp (Eq. 15 as written closed 2). */
static void test_impacts_and_failure(void)
{
    mft_model M;
    mft_dyn_opts o = mft_dyn_opts_default();
    mft_dyn_history h;
    mft_config c4 = mft_config_default();
    double dev = 0.0, wmax = 0.0;
    int i, st, imp = 0;
    c4.n_modules = 4;
    if (mft_model_init(&M, &c4, NULL, 0) != MFT_OK) { printf("model init failed\n"); exit(2); }
    o.t_end = 0.002; o.n_out = 40; o.h_max = 0.002 / 400.0; o.rho_inf = 0.8;
    o.load_end.Fz = 0.8;
    mft_dyn_history_alloc(&h, &M, MFT_CONTROL_FORCE, 41);
    st = mft_dynamic(&M, &o, &h, NULL);
    for (i = 1; i < h.count; ++i) {
        if (fabs(h.rec[i].balance - h.rec[0].balance) > dev) dev = fabs(h.rec[i].balance - h.rec[0].balance);
        if (h.rec[i].work > wmax) wmax = h.rec[i].work;
        imp += h.rec[i].impacts;
    }
    printf("     fast ramp: %d impacts, external work %.3e N mm, dissipated %.3e N mm\n", imp, wmax, h.rec[h.count - 1].dissipated);
    check(st == MFT_OK && imp > 0, "fast ramp runs through contact impacts", (double)imp, 1.0);
    check(dev < 1e-3 * wmax, "fast ramp: |balance(t) - balance(0)| / external work", dev / wmax, 1e-3);
    mft_dyn_history_free(&h);
    /* failure path: one Newton iteration allowed and no halving room */
    o = mft_dyn_opts_default();
    o.t_end = 2.0; o.n_out = 20; o.load_end.Fz = 1.6; o.newton.max_iter = 1; o.max_halvings = 2;
    mft_dyn_history_alloc(&h, &M, MFT_CONTROL_FORCE, 21);
    st = mft_dynamic(&M, &o, &h, NULL);
    check(st < 0 && h.status == st && h.count >= 1 && h.failed_t >= 0.0, "failed step: status returned, history kept", (double)h.count, 1.0);
    mft_dyn_history_free(&h);
}

/* Dissipative schemes on unresolved motion: the default mu (periods ~0.5 ms)
 * and h = 10 ms put every mode far beyond omega h = 1. Released from the
 * 0.98 N equilibrium under a held 1.0 N, the trapezoidal rule (rho_inf = 1)
 * keeps the oscillation energy E(0) - E_eq (its spectral radius is 1 at every
 * omega h), while rho_inf = 0 (spectral radius 0 at infinite frequency)
 * removes it and lands on the static equilibrium within a few steps.
 * E_eq = Pi_int(q_eq) - F (uz_eq - uz_0). */
static void test_rho_inf(void)
{
    mft_model M;
    mft_load ld;
    mft_energies eq;
    mft_end end0, endq;
    double x[128], xeq[128], Eeq, rhos[2] = {1.0, 0.0};
    int k, i, n;
    model3(&M, 0);
    static_state(&M, 1.0, xeq);
    static_state(&M, 0.98, x);
    memset(&ld, 0, sizeof ld);
    mft_energies_eval(&M, &ld, xeq, &eq);
    mft_end_outputs(&M, x, &end0);
    mft_end_outputs(&M, xeq, &endq);
    Eeq = eq.helical + eq.connector - 1.0 * (endq.uz - end0.uz);
    for (k = 0; k < 2; ++k) {
        mft_dyn_opts o = mft_dyn_opts_default();
        mft_dyn_history h;
        double E0, left, dq = 0.0;
        int st;
        /* rho_inf = 1: 12 steps. The trapezoidal rule is neutrally stable at
         * omega h >> 1 only for the linearised motion: here it holds the energy
         * to 1e-6 for ~16 steps and then drifts (the connectors creep past l1
         * and the tube snaps after ~20 steps; measured). Unresolved steps want
         * rho_inf < 1, the default (docs/DYNAMICS.md). rho_inf = 0: 40 steps. */
        n = rhos[k] == 1.0 ? 12 : 40;
        o.t_end = 0.01 * n; o.n_out = n; o.rho_inf = rhos[k]; o.x0 = x;
        o.load_start.Fz = o.load_end.Fz = 1.0;
        o.newton.tol_res = 1e-13; o.newton.tol_step = 1e-13;
        mft_dyn_history_alloc(&h, &M, MFT_CONTROL_FORCE, n + 1);
        st = mft_dynamic(&M, &o, &h, NULL);
        E0 = h.rec[0].balance;
        left = (h.rec[h.count - 1].balance - Eeq) / (E0 - Eeq);
        for (i = 0; i < M.nq; ++i) if (fabs(h.rec[h.count - 1].x[i] - xeq[i]) > dq) dq = fabs(h.rec[h.count - 1].x[i] - xeq[i]);
        printf("     rho_inf %.1f, h = 10 ms: oscillation energy left after %d steps %.3e of %.3e N mm, |q - q_eq| %.1e\n",
               rhos[k], n, h.rec[h.count - 1].balance - Eeq, E0 - Eeq, dq);
        if (rhos[k] == 1.0) {
            check(st == MFT_OK && fabs(left - 1.0) < 1e-2, "rho_inf 1 keeps the unresolved oscillation energy", left, 1.0);
        } else {
            check(st == MFT_OK && fabs(left) < 1e-3, "rho_inf 0 removes it (fraction left)", fabs(left), 1e-3);
            check(dq < 1e-6, "rho_inf 0 ends on the static equilibrium: |q - q_eq|", dq, 1e-6);
        }
        mft_dyn_history_free(&h);
    }
}

/* Displacement control, the solver back ends, the history CSV and argument
 * errors. */
static void test_api(void)
{
    mft_model M;
    mft_qs_opts qo;
    mft_history qh;
    mft_dyn_opts o = mft_dyn_opts_default();
    mft_dyn_history h;
    double Rqs, Rdyn, uzq;
    int st, solvers[3] = {MFT_SOLVER_GN_CHOLESKY, MFT_SOLVER_LAPACK_LU, MFT_SOLVER_LAPACK_CHOL}, k;
    char buf[64];
    model3(&M, 0);
    /* slow displacement ramp 0 -> 2 mm in 1 s vs the quasi-static sweep */
    memset(&qo, 0, sizeof qo);
    qo.nsteps = 20; qo.load_end.control = MFT_CONTROL_DISP; qo.load_end.uz = 2.0;
    mft_history_alloc(&qh, &M, MFT_CONTROL_DISP, 21);
    st = mft_quasistatic(&M, &qo, &qh, NULL);
    Rqs = qh.rec[qh.count - 1].end.reaction;
    o.t_end = 1.0; o.n_out = 20; o.load_start.control = o.load_end.control = MFT_CONTROL_DISP; o.load_end.uz = 2.0;
    mft_dyn_history_alloc(&h, &M, MFT_CONTROL_DISP, 21);
    st = mft_dynamic(&M, &o, &h, NULL);
    Rdyn = h.rec[h.count - 1].end.reaction;
    uzq = h.rec[h.count - 1].end.uz;
    printf("     displacement control to 2 mm: reaction %.6f N (quasi-static %.6f N), uz %.6f\n", Rdyn, Rqs, uzq);
    check(st == MFT_OK && fabs(Rdyn - Rqs) < 1e-6 && fabs(uzq - 2.0) < 1e-9, "displacement control: end reaction = quasi-static", fabs(Rdyn - Rqs), 1e-6);
    check(mft_dyn_history_write_csv("test_dynamic_history.csv", &M, &h) == MFT_OK, "history CSV written", 0.0, 0.0);
    {
        FILE *f = fopen("test_dynamic_history.csv", "r");
        int lines = 0;
        while (f && fgets(buf, sizeof buf, f)) if (strchr(buf, '\n')) ++lines;
        if (f) fclose(f);
        remove("test_dynamic_history.csv");
        check(lines == h.count + 1, "history CSV: header + one row per record", (double)lines, (double)(h.count + 1));
    }
    mft_dyn_history_free(&h);
    mft_history_free(&qh);
    /* back ends: the same smooth forced response with each solver */
    {
        double x[128], ref[64];
        int i;
        static_state(&M, 1.0, x);
        for (k = -1; k < 3; ++k) {
            mft_dyn_opts p = mft_dyn_opts_default();
            double err = 0.0;
            p.t_end = 0.1; p.n_out = 1; p.h_max = 0.01; p.rho_inf = 1.0; p.mu = 1e-3; p.x0 = x;
            p.load_start.Fz = 1.0; p.load_end.Fz = 1.05;
            if (k >= 0) p.newton.solver = solvers[k];
            mft_dyn_history_alloc(&h, &M, MFT_CONTROL_FORCE, 2);
            st = mft_dynamic(&M, &p, &h, NULL);
            if (k < 0) { memcpy(ref, h.rec[1].x, sizeof(double) * (size_t)M.nq); mft_dyn_history_free(&h); continue; }
#ifndef MFT_USE_LAPACKE
            if (k >= 1) {
                check(st == MFT_ERR_UNSUPPORTED, "LAPACK back end without MFT_USE_LAPACKE: MFT_ERR_UNSUPPORTED", (double)st, (double)MFT_ERR_UNSUPPORTED);
                mft_dyn_history_free(&h);
                continue;
            }
#endif
            for (i = 0; i < M.nq; ++i) if (fabs(h.rec[1].x[i] - ref[i]) > err) err = fabs(h.rec[1].x[i] - ref[i]);
            sprintf(buf, "solver %d gives the LU result", solvers[k]);
            check(st == MFT_OK && err < 1e-7, buf, err, 1e-7);
            mft_dyn_history_free(&h);
        }
    }
    /* argument errors */
    o = mft_dyn_opts_default();
    o.rho_inf = 1.5;
    mft_dyn_history_alloc(&h, &M, MFT_CONTROL_FORCE, 4);
    check(mft_dynamic(&M, &o, &h, NULL) == MFT_ERR_ARG, "rho_inf > 1 rejected", 0.0, 0.0);
    o.rho_inf = 0.0;
    o.n_out = 10; /* needs 11 records, the history holds 4 */
    st = mft_dynamic(&M, &o, &h, NULL);
    check(st == MFT_ERR_CAPACITY && h.count == 4, "too small a history: MFT_ERR_CAPACITY, records kept", (double)h.count, 4.0);
    mft_dyn_history_free(&h);
    {
        char small[64];
        check(mft_dyn_history_init(&h, &M, MFT_CONTROL_FORCE, 4, small, sizeof small) == MFT_ERR_NOMEM,
              "history init into a too small buffer: MFT_ERR_NOMEM", 0.0, 0.0);
    }
}

int main(void)
{
    test_mass();
    test_energy();
    test_order();
    test_quasistatic_limit();
    test_rho_inf();
    test_damping();
    test_impacts_and_failure();
    test_api();
    return mft_test_report();
}
