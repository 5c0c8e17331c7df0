/* test_tube.c - one tube, one force (docs/MODEL.md §7): the planar development
 * is the full circumference H = 2 pi R of the tube and carries the whole end
 * force, so an MFT and a Circular Folded Tube (CFT) of the same radius and
 * the same circular fold law snap at the same force, f(l1) * 2 pi R.
 *
 * Derivation. A CFT fold of length 2 pi R with uniform opening w carries
 * F = f(w) 2 pi R; under force control its closed branch ends at the peak
 * F* = f(l1) 2 pi R. In an MFT whose helical folds are stiff (k_helic large:
 * the module rotations phi ~ F / k_helic vanish) and whose interfaces are all
 * SPCs (w(x) = gamma - x tan phi1, uniform when phi1 -> 0), each connector is
 * the same uniform fold of length mft_model_fold_length() = H, so it snaps at
 * f(l1) H: the same F* iff H = 2 pi R. */
#include "mft.h"
#include "tests/mft_test.h"
#include "tests/test_common.h"

/* first force of a ramp 0..Fmax (n steps) at which the CFT's u jumps by more
 * than 10x the previous increment */
static double cft_snap(const mft_law *law, double R, double Fmax, int n)
{
    mft_cft_model c;
    static double F[4096], u[4096];
    int i;
    memset(&c, 0, sizeof c);
    c.law = *law;
    c.folds = 1;
    c.R = R;
    for (i = 0; i < n; ++i) F[i] = Fmax * (i + 1) / n;
    if (mft_cft_simulate(&c, n, NULL, F, u, NULL) != MFT_OK) return -1.0;
    for (i = 2; i < n; ++i)
        if (u[i] - u[i - 1] > 10.0 * (u[i - 1] - u[i - 2])) return F[i];
    return -1.0;
}

/* first force of a quasi-static ramp at which a circular fold opens */
static double mft_snap(const mft_law *law, double R, int N, double Fmax, int n, double *H)
{
    mft_config c = mft_config_default();
    mft_model M;
    mft_qs_opts o;
    mft_history h;
    char msg[256];
    int i, s, bits[2 * MFT_MAX_MODULES];
    double Fs = -1.0;
    c.n_modules = N;
    c.R = R;
    c.circ_default = *law;
    mft_law_linear(&c.helic_default, 200.0); /* stiff helical folds */
    for (i = 0; i + 1 < N; ++i) c.connector[i] = MFT_CON_SPC;
    if (mft_model_init(&M, &c, msg, sizeof msg) != MFT_OK) { printf("   %s\n", msg); return -1.0; }
    *H = mft_model_fold_length(&M);
    memset(&o, 0, sizeof o);
    o.nsteps = n;
    o.load_end.Fz = Fmax;
    if (mft_history_alloc(&h, &M, MFT_CONTROL_FORCE, n + 1) != MFT_OK) return -1.0;
    mft_quasistatic(&M, &o, &h, NULL);
    for (s = 0; s < h.count && Fs < 0.0; ++s) {
        int nb = mft_fold_states(&M, h.rec[s].x, bits);
        for (i = 1; i < nb; i += 2)
            if (bits[i]) { Fs = h.rec[s].load.Fz; break; }
    }
    mft_history_free(&h);
    return Fs;
}


/* ---- reconstruction vs energy gaps (docs/MODEL.md §5) ---- */
static const double *nd(const double *X, int m, int n) { return X + (m * MFT_NODES + n) * 2; }
static double cross2(const double *a, const double *b) { return a[0] * b[1] - a[1] * b[0]; }

typedef struct gapstat {
    double spc0, spcH, tpc_z, tpc_s, ovl_spc, ovl_tpc_match, ovl_tpc_std, base;
} gapstat;

/* One state: SPC gaps at x = 0 and x = H measured from the upstream face
 * (point B + x tau) along its normal to the downstream face line (the
 * geometric meaning of Eq. 15's w(x) = gamma - x tan phi1); TPC gap at the
 * pair origin along the upstream frame's axes; overlap = largest penetration
 * of a downstream face node behind the upstream face line. */
static void gaps_state(const mft_model *M, const double *x, gapstat *g)
{
    double X[MFT_MAX_MODULES * MFT_NODES * 2];
    int j;
    mft_global_nodes(M, x, X);
    g->base = fmax(g->base, fmax(fabs(nd(X, 0, MFT_NODE_A)[0]), fabs(nd(X, 0, MFT_NODE_A)[1])));
    g->base = fmax(g->base, fmax(fabs(nd(X, 0, MFT_NODE_G)[0]), fabs(fabs(nd(X, 0, MFT_NODE_G)[1]) - M->H)));
    for (j = 0; j + 1 < M->N; ++j) {
        int k = j, n = j + 1, q, zk = M->mir[k] == 2, zn = M->mir[n] == 2, np;
        double w[4], tau[2], nu[2], L, ez[2], es[2];
        const double *B = nd(X, k, zk ? MFT_NODE_A : MFT_NODE_B), *C = nd(X, k, zk ? MFT_NODE_D : MFT_NODE_C);
        const double *An = nd(X, n, zn ? MFT_NODE_B : MFT_NODE_A), *Dn = nd(X, n, zn ? MFT_NODE_C : MFT_NODE_D);
        const double *Ak = nd(X, k, MFT_NODE_A), *Gk = nd(X, k, MFT_NODE_G);
        static const int up_std[4] = {MFT_NODE_A, MFT_NODE_D, MFT_NODE_E, MFT_NODE_G}, up_z[4] = {MFT_NODE_B, MFT_NODE_C, MFT_NODE_B, MFT_NODE_C};
        double ovl = 0.0;
        np = mft_connector_elongations(M, x, j, w);
        /* upstream frame axes from its pivots A, G (fixed in its frame) */
        es[0] = (Gk[0] - Ak[0]) / (M->mir[k] == 1 ? -M->H : M->H);
        es[1] = (Gk[1] - Ak[1]) / (M->mir[k] == 1 ? -M->H : M->H);
        ez[0] = es[1]; ez[1] = -es[0];
        tau[0] = C[0] - B[0]; tau[1] = C[1] - B[1];
        L = hypot(tau[0], tau[1]); tau[0] /= L; tau[1] /= L;
        nu[0] = tau[1]; nu[1] = -tau[0];
        if (nu[0] * ez[0] + nu[1] * ez[1] < 0.0) { nu[0] = -nu[0]; nu[1] = -nu[1]; }
        if (np == 1) {
            double d[2] = {Dn[0] - An[0], Dn[1] - An[1]}, r0[2], rH[2];
            double H = M->mir[k] == 1 ? -M->H : M->H; /* tau points from B toward C */
            r0[0] = An[0] - B[0]; r0[1] = An[1] - B[1];
            rH[0] = An[0] - (B[0] + fabs(H) * tau[0]); rH[1] = An[1] - (B[1] + fabs(H) * tau[1]);
            g->spc0 = fmax(g->spc0, fabs(cross2(r0, d) / cross2(nu, d) - w[0]));
            g->spcH = fmax(g->spcH, fabs(cross2(rH, d) / cross2(nu, d) - w[1]));
        } else if (!zn) {
            double r[2] = {An[0] - B[0], An[1] - B[1]};
            g->tpc_z = fmax(g->tpc_z, fabs(r[0] * ez[0] + r[1] * ez[1] - w[0]));
            g->tpc_s = fmax(g->tpc_s, fabs(r[0] * es[0] + r[1] * es[1]));
        }
        for (q = 0; q < 4; ++q) {
            const double *P = nd(X, n, zn ? up_z[q] : up_std[q]);
            double sd = (P[0] - B[0]) * nu[0] + (P[1] - B[1]) * nu[1];
            if (-sd > ovl) ovl = -sd;
        }
        if (np == 1) g->ovl_spc = fmax(g->ovl_spc, ovl);
        else if (zk) g->ovl_tpc_match = fmax(g->ovl_tpc_match, ovl);
        else g->ovl_tpc_std = fmax(g->ovl_tpc_std, ovl);
    }
}

static void test_gaps_in_sweeps(void)
{
    static const char *rd[6][2] = {{"STS", "ssss"}, {"SSS", "ssss"}, {"TTT", "ssss"}, {"TST", "ssss"},
                                   {"STS", "szsz"}, {"SSS", "szsz"}};
    static mft_state st[512];
    double kh[3] = {1.3, -1.0, 1.3}, bh[2] = {0.2, 1.3};
    int r, ch, i;
    TEST_SECTION("clamped chain: reconstructed gaps equal the energy's gaps, no overlap, in every stable state of the sweeps");
    for (ch = 0; ch < 2; ++ch)
        for (r = 0; r < 6; ++r) {
            mft_config c = mft_config_default();
            mft_model M;
            mft_sweep_info info;
            gapstat g;
            int n, j, ntpc_std = 0;
            char buf[300];
            c.n_modules = 4;
            c.chain = ch == 0 ? MFT_CHAIN_CLAMPED : MFT_CHAIN_LITERAL;
            mft_law_trilinear(&c.helic_default, kh, bh); /* the chosen law of docs/STUDIES.md §4 */
            for (j = 0; j < 3; ++j) c.connector[j] = rd[r][0][j] == 'T' ? MFT_CON_TPC : MFT_CON_SPC;
            for (j = 0; j < 4; ++j)
                c.hand[j] = rd[r][1][j] == 'm' ? MFT_HAND_MIRRORED : rd[r][1][j] == 'z' ? MFT_HAND_MIRRORED_Z : MFT_HAND_STANDARD;
            mft_model_init(&M, &c, NULL, 0);
            for (j = 0; j < 3; ++j) ntpc_std += M.con[j] == MFT_CON_TPC && M.mir[j] != 2;
            if (mft_sweep(&M, NULL, st, 512, &n, NULL, &info, NULL) != MFT_OK) n = 0;
            memset(&g, 0, sizeof g);
            for (i = 0; i < n; ++i) gaps_state(&M, st[i].x, &g);
            snprintf(buf, sizeof buf, "%s %s %s: %d states; |SPC gap - Eq. 15| %.1e (x=0) %.1e (x=H); TPC origin %.1e/%.1e; overlap SPC %.1e, TPC (split upstream face) %.1e, TPC behind a standard module %.2f mm; base %.0e",
                     ch == 0 ? "clamped" : "literal", rd[r][0], rd[r][1], n, g.spc0, g.spcH, g.tpc_z, g.tpc_s, g.ovl_spc,
                     g.ovl_tpc_match, g.ovl_tpc_std, g.base);
            if (ch == 0) {
                mft_test_record_(n > 0 && g.spc0 < 1e-12 && g.spcH < 1e-12 && g.tpc_z < 1e-12 && g.tpc_s < 1e-12 &&
                                     g.ovl_spc < 2e-4 && g.ovl_tpc_match < 2e-4 && g.base < 1e-14,
                                 __FILE__, __LINE__, buf);
            } else {
                /* the literal chain: the SPC gap is gamma - u_k (wrong by u_k) whenever an SPC is present */
                int has_spc = strchr(rd[r][0], 'S') != NULL;
                mft_test_record_(!has_spc || g.spc0 > 1e-3, __FILE__, __LINE__, buf);
            }
            if (ch == 0 && ntpc_std) printf("   (a TPC behind a standard module: Eq. 15 pair 2 uses phi2 of a module whose downstream face is element 1)\n");
        }
}

int main(void)
{
    mft_law law;
    static const double Rs[2] = {2.0, 3.0};
    static const int Ns[2] = {2, 4};
    int r, k;
    printf("test_tube (mft %s)\n", mft_version());
    TEST_SECTION("a CFT-calibrated fold law predicts the MFT's circular-fold snap force (same R)");
    mft_law_table_s1_circ(&law);
    for (r = 0; r < 2; ++r) {
        double R = Rs[r], Fpeak = mft_law_force(&law, law.brk[0]) * 2.0 * TC_PI * R;
        double Fmax = 1.5 * Fpeak, dF = Fmax / 301.0, Fc = cft_snap(&law, R, Fmax, 301); /* grid misses F* */
        printf("   R = %.1f mm: CFT peak f(l1) 2 pi R = %.4f N, CFT snaps at %.4f N\n", R, Fpeak, Fc);
        EXPECT_TRUE(Fc > Fpeak && Fc <= Fpeak + dF);
        for (k = 0; k < 2; ++k) {
            double H = 0.0, Fm = mft_snap(&law, R, Ns[k], Fmax, 301, &H);
            printf("   R = %.1f, N = %d all-SPC, stiff helical: fold length %.4f mm, MFT snaps at %.4f N\n", R, Ns[k], H, Fm);
            EXPECT_NEAR(H, 2.0 * TC_PI * R, 1e-12);
            /* same step grid as the CFT: the same first step past F* (up to
             * the O(F/k_helic) non-uniformity, far below one step) */
            EXPECT_TRUE(Fm > Fpeak && Fm <= Fpeak + dF);
            EXPECT_NEAR(Fm, Fc, 1e-12);
        }
    }
    test_gaps_in_sweeps();
    return mft_test_report();
}
