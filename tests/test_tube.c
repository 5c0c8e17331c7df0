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
#include "examples/perturb_back.h"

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


/* ---- reconstruction vs energy gaps (docs/MODEL.md §4-5) ----
 * Asserted: under the defaults (face gaps, MFT_CONFORM_FACES, and the clamped
 * chain) the reconstructed gaps equal the energy's at every pair end
 * (1e-12 mm), no module penetrates another by more than the soft-min's
 * tau ln 4, every relaxation of the sweep converges and every kept state
 * comes back from 5 random perturbations (|dq| <= 1e-3, the brute-force check
 * of tests/test_studies.c); under Eq. 15 as written (MFT_CONFORM_EQ15, the
 * default before the face gaps) every sweep with a TPC behind a standard module
 * overlaps by more than 1 mm (the derivation of §4: pair 2 starts at
 * gamma + H tan phi1^(k), Eq. 15 puts it at gamma); under the literal chain
 * the SPC gap is off by u_k.
 * Measured on the global node positions alone. The connector frame is the
 * downstream module's frame (axes from its pivots A, G); heights h and axial
 * positions z are taken from the upstream anchor b (node B of a standard
 * module k, node A of one mirrored in z). Each face piece is the line through
 * two of its nodes: upstream k whole B-C, split A-D | G-E; downstream n split
 * A-D | G-E, whole B-C (mirrored in z). The reconstructed gap at height h on
 * piece p is z_n(h) - z_k(h); the energy's are mft_connector_elongations at
 * h = 0, H1 (pair 1) and H, H1 (pair 2), or 0, H (one pair). Overlap: the
 * largest penetration of any face node of one module behind the other's face
 * piece at that node's height. */
static const double *nd(const double *X, int m, int n) { return X + (m * MFT_NODES + n) * 2; }

typedef struct gapstat {
    double gap_spc, gap_tpc, ovl_spc, ovl_tpc, base, top_law; /* top_law: |G-end gap - (gamma + H tan phi1^(k))| */
    int ntop;
} gapstat;

typedef struct frame { double b[2], ez[2], es[2]; } frame;
static double fh(const frame *f, const double *P) { return (P[0] - f->b[0]) * f->es[0] + (P[1] - f->b[1]) * f->es[1]; }
static double fz(const frame *f, const double *P) { return (P[0] - f->b[0]) * f->ez[0] + (P[1] - f->b[1]) * f->ez[1]; }
static double line_z(const frame *f, const double *P, const double *Q, double h)
{
    return fz(f, P) + (h - fh(f, P)) * (fz(f, Q) - fz(f, P)) / (fh(f, Q) - fh(f, P));
}
/* the two nodes of piece p of module m's face (up = upstream module) */
static void piece_nodes(const mft_model *M, const double *X, int m, int up, int p, const double **P, const double **Q)
{
    int z = M->mir[m] == 2, split = up ? z : !z;
    if (!split) { *P = nd(X, m, MFT_NODE_B); *Q = nd(X, m, MFT_NODE_C); return; }
    *P = nd(X, m, p == 0 ? MFT_NODE_A : MFT_NODE_G);
    *Q = nd(X, m, p == 0 ? MFT_NODE_D : MFT_NODE_E);
}
static double face_z(const mft_model *M, const double *X, const frame *f, int m, int up, double h)
{
    const double *P, *Q;
    piece_nodes(M, X, m, up, h < M->H1 ? 0 : 1, &P, &Q);
    return line_z(f, P, Q, h);
}

static void gaps_state(const mft_model *M, const double *x, gapstat *g)
{
    double X[MFT_MAX_MODULES * MFT_NODES * 2], X0[MFT_MAX_MODULES * MFT_NODES * 2], q0[4 * MFT_MAX_MODULES];
    int j, i;
    mft_global_nodes(M, x, X);
    memset(q0, 0, sizeof q0);
    mft_global_nodes(M, q0, X0);
    /* clamped base: module 0's pivots A and G stay at their reference places */
    for (i = 0; i < 2; ++i) {
        g->base = fmax(g->base, fabs(nd(X, 0, MFT_NODE_A)[i] - nd(X0, 0, MFT_NODE_A)[i]));
        g->base = fmax(g->base, fabs(nd(X, 0, MFT_NODE_G)[i] - nd(X0, 0, MFT_NODE_G)[i]));
    }
    for (j = 0; j + 1 < M->N; ++j) {
        int k = j, n = j + 1, np, p, zk = M->mir[k] == 2, zn = M->mir[n] == 2;
        static const int nodes_split[4] = {MFT_NODE_A, MFT_NODE_D, MFT_NODE_E, MFT_NODE_G}, nodes_whole[2] = {MFT_NODE_B, MFT_NODE_C};
        double w[4], hs[4], err = 0.0, ovl = 0.0;
        const double *An = nd(X, n, MFT_NODE_A), *Gn = nd(X, n, MFT_NODE_G), *P, *Q;
        frame f;
        f.es[0] = (Gn[0] - An[0]) / M->H; f.es[1] = (Gn[1] - An[1]) / M->H;
        f.ez[0] = f.es[1]; f.ez[1] = -f.es[0];
        memcpy(f.b, nd(X, k, zk ? MFT_NODE_A : MFT_NODE_B), sizeof f.b);
        np = mft_connector_elongations(M, x, j, w);
        hs[0] = 0.0; hs[1] = np == 1 ? M->H : M->H1; hs[2] = M->H; hs[3] = M->H1;
        for (i = 0; i < 2 * np; ++i) {
            double zn_, zk_;
            p = i / 2;
            piece_nodes(M, X, n, 0, p, &P, &Q); zn_ = line_z(&f, P, Q, hs[i]);
            piece_nodes(M, X, k, 1, p, &P, &Q); zk_ = line_z(&f, P, Q, hs[i]);
            err = fmax(err, fabs(zn_ - zk_ - w[i]));
        }
        /* the derivation of docs/MODEL.md §4: behind a whole upstream face a TPC's
         * G end sits at gamma + H tan phi1^(k), whatever the energy says */
        if (M->con[j] == MFT_CON_TPC && !zk && !zn) {
            const double *Pk, *Qk;
            piece_nodes(M, X, k, 1, 1, &Pk, &Qk);
            g->top_law = fmax(g->top_law, fabs(fz(&f, Gn) - line_z(&f, Pk, Qk, M->H) -
                                               (x[3 * M->N + j] + M->H * tan(x[3 * k + 1]))));
            g->ntop++;
        }
        /* penetration of either module's face nodes behind the other's face */
        for (i = 0; i < (zn ? 2 : 4); ++i) {
            const double *R = nd(X, n, zn ? nodes_whole[i] : nodes_split[i]);
            ovl = fmax(ovl, face_z(M, X, &f, k, 1, fh(&f, R)) - fz(&f, R));
        }
        for (i = 0; i < (zk ? 4 : 2); ++i) {
            const double *R = nd(X, k, zk ? nodes_split[i] : nodes_whole[i]);
            ovl = fmax(ovl, fz(&f, R) - face_z(M, X, &f, n, 0, fh(&f, R)));
        }
        if (M->con[j] == MFT_CON_SPC) { g->gap_spc = fmax(g->gap_spc, err); g->ovl_spc = fmax(g->ovl_spc, ovl); }
        else { g->gap_tpc = fmax(g->gap_tpc, err); g->ovl_tpc = fmax(g->ovl_tpc, ovl); }
    }
}

/* States of st that come back from 5 random perturbations |dq| <= 1e-3 under
 * the pseudo-transient relaxation (examples/perturb_back.h: the same fold
 * states and q within 1e-5); one generator across all calls. */
static double tube_draw(void *rng) { return mft_test_uniform((mft_test_rng *)rng, -1.0, 1.0); }

static int perturbed_back(const mft_model *M, const mft_state *st, int n)
{
    static mft_test_rng rng = {88172645463325252ULL};
    return ex_perturbed_back(M, st, n, 1, tube_draw, &rng);
}

static int has_label(const mft_state *st, int n, const char *lab)
{
    int i;
    for (i = 0; i < n; ++i) if (strcmp(st[i].label, lab) == 0) return 1;
    return 0;
}

static void test_gaps_in_sweeps(void)
{
    static const char *rd[7][2] = {{"STS", "ssss"}, {"SSS", "ssss"}, {"TTT", "ssss"}, {"TST", "ssss"},
                                   {"STS", "szsz"}, {"SSS", "szsz"}, {"TST", "zszs"}};
    static const char *form[3] = {"defaults: clamped, face gaps", "clamped, Eq. 15 as written (MFT_CONFORM_EQ15)", "literal chain, Eq. 15"};
    static mft_state st[512];
    double kh[3] = {1.3, -1.0, 1.3}, bh[2] = {0.2, 1.3};
    int r, v, i;
    TEST_SECTION("reconstructed gaps equal the energy's gaps and no two modules overlap, in every stable state of the sweeps");
    for (v = 0; v < 3; ++v)
        for (r = 0; r < 7; ++r) {
            mft_config c = mft_config_default();
            mft_model M;
            mft_sweep_info info;
            gapstat g;
            int n, j, one = 0;
            char buf[400];
            c.n_modules = 4;
            c.chain = v == 2 ? MFT_CHAIN_LITERAL : MFT_CHAIN_CLAMPED;
            if (v > 0) c.connector_form = MFT_CONFORM_EQ15; /* v == 0: the default */
            mft_law_trilinear(&c.helic_default, kh, bh); /* the chosen law of docs/STUDIES.md §4 */
            for (j = 0; j < 3; ++j) c.connector[j] = rd[r][0][j] == 'T' ? MFT_CON_TPC : MFT_CON_SPC;
            for (j = 0; j < 4; ++j)
                c.hand[j] = rd[r][1][j] == 'm' ? MFT_HAND_MIRRORED : rd[r][1][j] == 'z' ? MFT_HAND_MIRRORED_Z : MFT_HAND_STANDARD;
            mft_model_init(&M, &c, NULL, 0);
            if (mft_sweep(&M, NULL, st, 512, &n, NULL, &info, NULL) != MFT_OK) n = 0;
            memset(&g, 0, sizeof g);
            for (i = 0; i < n; ++i) {
                int bits[16], nb = mft_fold_states(&M, st[i].x, bits), b, h = 0;
                for (b = 0; b < nb; b += 2) h += bits[b];
                one += h == 1;
                gaps_state(&M, st[i].x, &g);
            }
            snprintf(buf, sizeof buf, "%s %s %s: %d states (1B %s, one open helical %d, %d failed relaxations); |gap - energy| SPC %.1e, TPC %.1e mm; overlap SPC %.1e, TPC %.2e mm; base %.0e",
                     form[v], rd[r][0], rd[r][1], n, has_label(st, n, "1B") ? "stable" : "not stable", one, info.nfailed,
                     g.gap_spc, g.gap_tpc, g.ovl_spc, g.ovl_tpc, g.base);
            printf("   %s\n", buf);
            if (g.ntop && v < 2) { /* the clamped chain places the TPC at b + [gamma, 0] */
                snprintf(buf, sizeof buf, "%s %s %s: TPC behind a whole face, G-end gap = gamma + H tan phi1^(k) to %.1e mm (%d interfaces x states)",
                         form[v], rd[r][0], rd[r][1], g.top_law, g.ntop);
                mft_test_record_(g.top_law < 1e-12, __FILE__, __LINE__, buf);
            }
            if (v == 0) {
                int back;
                /* tau ln 4 = 1.4e-4 mm: the soft-min lets the most restrictive end
                 * penetrate by at most that (docs/MODEL.md §3) */
                mft_test_record_(M.conform == MFT_CONFORM_FACES && n > 0 && g.gap_spc < 1e-12 && g.gap_tpc < 1e-12 &&
                                     g.ovl_spc < 2e-4 && g.ovl_tpc < 2e-4 && g.base < 1e-14,
                                 __FILE__, __LINE__, buf);
                /* the pseudo-transient relaxation finds every state and returns
                 * to each (docs/MODEL.md §8, Newton finish) */
                back = perturbed_back(&M, st, n);
                snprintf(buf, sizeof buf, "%s %s %s: %d of %d relaxations failed; %d of %d states came back from 5 perturbations",
                         form[v], rd[r][0], rd[r][1], info.nfailed, info.ncombos, back, n);
                mft_test_record_(info.nfailed == 0 && back == n, __FILE__, __LINE__, buf);
            } else if (v == 1) {
                /* Eq. 15 as written: a TPC behind a standard module (whole face B-C)
                 * puts pair 2's origin at gamma, the geometry at gamma + H tan phi1^(k):
                 * the modules overlap by mm in the open-helical states */
                int tpc_std = 0;
                for (j = 0; j < 3; ++j) tpc_std |= M.con[j] == MFT_CON_TPC && M.mir[j] != 2;
                mft_test_record_(!tpc_std || (g.gap_tpc > 1e-2 && g.ovl_tpc > 1.0), __FILE__, __LINE__, buf);
            } else {
                /* the literal chain: the SPC gap is gamma - u_k (wrong by u_k) whenever an SPC is present */
                int has_spc = strchr(rd[r][0], 'S') != NULL;
                mft_test_record_(!has_spc || g.gap_spc > 1e-3, __FILE__, __LINE__, buf);
            }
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
