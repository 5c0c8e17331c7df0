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
    mft_quasistatic(&M, &o, &h);
    for (s = 0; s < h.count && Fs < 0.0; ++s) {
        int nb = mft_fold_states(&M, h.rec[s].x, bits);
        for (i = 1; i < nb; i += 2)
            if (bits[i]) { Fs = h.rec[s].load.Fz; break; }
    }
    mft_history_free(&h);
    return Fs;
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
    return mft_test_report();
}
