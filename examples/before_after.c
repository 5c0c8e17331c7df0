/* examples/before_after.c - the figures that the tube convention (H = 2 pi R,
 * docs/MODEL.md §7) and the clamped chain (§5) move, printed before/after
 * from the code as it is. "before" = H = pi R with the literal chain (the
 * earlier defaults, still selectable), "after" = the defaults.
 *
 *   cc -std=c99 -O2 -I. examples/before_after.c -o build/before_after -lm
 *   build/before_after            (about 1 s; make docs writes its output
 *                                  into docs/numbers.txt)
 * Every line is "key = value" so that tests/test_docs.c can check the
 * numbers quoted in README.md and docs/ against it. */
#define MFT_IMPLEMENTATION
#include "mft.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

static mft_state st[512];

static void s11(const char *tag, double hf, int chain)
{
    mft_config c = mft_config_default();
    mft_model M;
    mft_sweep_info info;
    double kh[3] = {1.3, -1.0, 1.3}, bh[2] = {0.2, 1.3}, l0, uz = 0.0, us = 0.0, u0 = 0.0;
    int n = 0, i, one = 0, i01, i1b;
    c.n_modules = 4;
    c.H_factor = hf;
    c.chain = chain;
    mft_law_trilinear(&c.helic_default, kh, bh); /* chosen, not from the SI (docs/STUDIES.md §4) */
    mft_model_init(&M, &c, NULL, 0);
    l0 = M.N * M.l;
    if (mft_sweep(&M, NULL, st, 512, &n, NULL, &info, NULL) != MFT_OK) n = 0;
    for (i = 0; i < n; ++i) {
        one += mft_state_open_helical(&M, &st[i]) == 1;
        uz = fmax(uz, st[i].end.uz / l0);
        us = fmax(us, fabs(st[i].end.us) / l0);
    }
    if (mft_state_find(st, n, "01", &i01) == MFT_OK) {
        double X[4 * MFT_NODES * 2];
        mft_global_nodes(&M, st[i01].x, X);
        u0 = X[MFT_NODE_A * 2]; /* module 0's node A: the base face's axial position */
    }
    printf("s11_%s_states = %d\n", tag, n);
    printf("s11_%s_has_1B = %d\n", tag, mft_state_find(st, n, "1B", &i1b) == MFT_OK);
    printf("s11_%s_one_open_fraction = %.2f\n", tag, n ? (double)one / n : 0.0);
    printf("s11_%s_max_uz_over_l0 = %.3f\n", tag, uz);
    printf("s11_%s_max_abs_us_over_l0 = %.3f\n", tag, us);
    printf("s11_%s_state01_base_face_z = %.3f\n", tag, u0);
}

static void ramp(const char *tag, double hf, int chain)
{
    mft_config c = mft_config_default();
    mft_model M;
    mft_qs_opts o;
    mft_history h;
    int s, first = -1, bits[2 * MFT_MAX_MODULES], nb, i;
    c.H_factor = hf;
    c.chain = chain;
    mft_model_init(&M, &c, NULL, 0);
    memset(&o, 0, sizeof o);
    o.nsteps = 32;
    o.load_end.Fz = 1.6;
    mft_history_alloc(&h, &M, MFT_CONTROL_FORCE, o.nsteps + 1);
    mft_quasistatic(&M, &o, &h, NULL);
    for (s = 0; s < h.count && first < 0; ++s) {
        nb = mft_fold_states(&M, h.rec[s].x, bits);
        for (i = 1; i < nb; i += 2) if (bits[i]) { first = s; break; }
    }
    printf("ramp_%s_fold_length_mm = %.4f\n", tag, mft_model_fold_length(&M));
    printf("ramp_%s_uniform_snap_N = %.4f\n", tag, 0.18 * mft_model_fold_length(&M));
    printf("ramp_%s_first_open_N = %.4f\n", tag, first >= 0 ? h.rec[first].load.Fz : -1.0);
    printf("ramp_%s_uz_at_1p6 = %.3f\n", tag, h.rec[h.count - 1].end.uz);
    printf("ramp_%s_us_at_1p6 = %.3f\n", tag, h.rec[h.count - 1].end.us);
    printf("ramp_%s_theta_at_1p6 = %.3f\n", tag, h.rec[h.count - 1].end.theta);
    printf("ramp_%s_H1_mm = %.4f\n", tag, M.H1);
    mft_history_free(&h);
}

/* S9's dynamic ramp F = 0.8 t N, 0 <= t <= 2 s on the Table S1 tube */
static void dyn(const char *tag, double hf, int chain)
{
    mft_config c = mft_config_default();
    mft_model M;
    mft_dyn_opts o = mft_dyn_opts_default();
    mft_dyn_history h;
    int st, bits[2 * MFT_MAX_MODULES], nb;
    char lab[20] = "-";
    c.H_factor = hf;
    c.chain = chain;
    mft_model_init(&M, &c, NULL, 0);
    o.t_end = 2.0;
    o.n_out = 40;
    o.load_end.Fz = 1.6;
    mft_dyn_history_alloc(&h, &M, MFT_CONTROL_FORCE, o.n_out + 1);
    st = mft_dynamic(&M, &o, &h, NULL);
    if (h.count > 0) {
        nb = mft_fold_states(&M, h.rec[h.count - 1].x, bits);
        mft_state_label(bits, nb, lab);
    }
    printf("dyn_%s_status = %d\n", tag, st);
    printf("dyn_%s_t_end = %.3f\n", tag, h.count ? h.rec[h.count - 1].t : -1.0);
    printf("dyn_%s_uz_at_2s = %.3f\n", tag, h.count ? h.rec[h.count - 1].end.uz : 0.0);
    printf("dyn_%s_us_at_2s = %.3f\n", tag, h.count ? h.rec[h.count - 1].end.us : 0.0);
    printf("dyn_%s_state_at_2s = %s\n", tag, lab);
    mft_dyn_history_free(&h);
}

int main(void)
{
    printf("# written by build/before_after (make docs): before = H pi R + literal chain, after = defaults\n");
    ramp("before", 1.0, MFT_CHAIN_LITERAL);
    ramp("after", 2.0, MFT_CHAIN_CLAMPED);
    ramp("2piR_literal", 2.0, MFT_CHAIN_LITERAL);
    dyn("before", 1.0, MFT_CHAIN_LITERAL);
    dyn("after", 2.0, MFT_CHAIN_CLAMPED);
    s11("before", 1.0, MFT_CHAIN_LITERAL);
    s11("piR_clamped", 1.0, MFT_CHAIN_CLAMPED);
    s11("2piR_literal", 2.0, MFT_CHAIN_LITERAL);
    s11("after", 2.0, MFT_CHAIN_CLAMPED);
    return 0;
}
