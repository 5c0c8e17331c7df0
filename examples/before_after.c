/* examples/before_after.c - the figures that the tube convention (H = 2 pi R,
 * docs/MODEL.md §7), the clamped chain (§5) and the face gaps of the
 * connectors (§4) move, printed before/after from the code as it is.
 * "before" = H = pi R, literal chain, Eq. 15 as written (the earlier
 * defaults, still selectable); "after" = the defaults (H = 2 pi R, clamped
 * chain, face gaps of the connectors); "eq15" = the defaults with Eq. 15 as
 * written (config.connector_form = MFT_CONFORM_EQ15, the default before the
 * face gaps).
 *
 *   cc -std=c99 -O2 -I. examples/before_after.c -o build/before_after -lm
 *   build/before_after [--quiet]  (1-4 s; make docs writes its output into
 *                                  docs/numbers.txt; progress on stderr)
 * Every line is "key = value" so that tests/test_docs.c can check the
 * numbers quoted in README.md and docs/ against it. */
#if !defined(_WIN32) && !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L /* isatty: a progress line rewritten in place on a terminal */
#endif
#define MFT_IMPLEMENTATION
#include "mft.h"
#include "examples/mft_svg.h" /* ex_progress */
#include "examples/perturb_back.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

static mft_state st[512];

/* one configuration of the comparison */
typedef struct variant { const char *tag; double hf; int chain, conform; } variant;
static void apply(mft_config *c, const variant *v)
{
    c->H_factor = v->hf;
    c->chain = v->chain;
    c->connector_form = v->conform;
}

/* Brute-force stability check of docs/STUDIES.md §10 (examples/perturb_back.h):
 * every stable state perturbed 5 times (|dq| <= 1e-3, fixed seed: the same
 * xorshift sequence for each count), by the pseudo-transient relaxation and
 * by plain Newton; counts the states that did not come back. */
static double xorshift_draw(void *rng)
{
    unsigned long long *r = (unsigned long long *)rng;
    *r ^= *r << 13; *r ^= *r >> 7; *r ^= *r << 17;
    return 2.0 * (double)(*r >> 11) / 9007199254740992.0 - 1.0;
}

static int not_back(const mft_model *M, const mft_state *s, int n, int relax)
{
    unsigned long long r = 88172645463325252ULL;
    return n - ex_perturbed_back(M, s, n, relax, xorshift_draw, &r);
}

static void s11(const variant *v)
{
    const char *tag = v->tag;
    mft_config c = mft_config_default();
    mft_model M;
    mft_sweep_info info;
    double kh[3] = {1.3, -1.0, 1.3}, bh[2] = {0.2, 1.3}, l0, uz = 0.0, us = 0.0, u0 = 0.0;
    int n = 0, i, one = 0, i01, i1b;
    c.n_modules = 4;
    apply(&c, v);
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
    printf("s11_%s_failed_relaxations = %d\n", tag, n ? info.nfailed : -1);
    printf("s11_%s_has_1B = %d\n", tag, mft_state_find(st, n, "1B", &i1b) == MFT_OK);
    printf("s11_%s_one_open_fraction = %.2f\n", tag, n ? (double)one / n : 0.0);
    printf("s11_%s_max_uz_over_l0 = %.3f\n", tag, uz);
    printf("s11_%s_max_abs_us_over_l0 = %.3f\n", tag, us);
    printf("s11_%s_state01_base_face_z = %.3f\n", tag, u0);
    if (v->conform != MFT_CONFORM_EQ15 || v->chain == MFT_CHAIN_CLAMPED) {
        int bp = not_back(&M, st, n, 1), bn = not_back(&M, st, n, 0);
        printf("s11_%s_perturbed_not_back_relax = %d\n", tag, bp);
        printf("s11_%s_perturbed_not_back_newton = %d\n", tag, bn);
    }
    {
        /* S12's end slope: theta / theta_ref in bins centred at 0, 1/3, 2/3, 1
         * (theta_ref = the largest |theta|, signed) */
        double tref = 0.0, th[512];
        int cnt[4];
        for (i = 0; i < n; ++i) if (fabs(st[i].end.theta) > fabs(tref)) tref = st[i].end.theta;
        for (i = 0; i < n; ++i) th[i] = tref != 0.0 ? st[i].end.theta / tref : 0.0;
        mft_histogram(th, n, -1.0 / 6.0, 1.0 + 1.0 / 6.0, 4, cnt);
        printf("s11_%s_slope_counts_0_13_23_1 = %d %d %d %d\n", tag, cnt[0], cnt[1], cnt[2], cnt[3]);
    }
}

static void ramp(const variant *v)
{
    const char *tag = v->tag;
    mft_config c = mft_config_default();
    mft_model M;
    mft_qs_opts o;
    mft_history h;
    int s, first = -1, bits[2 * MFT_MAX_MODULES], nb, i;
    apply(&c, v);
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
static void dyn(const variant *v)
{
    const char *tag = v->tag;
    mft_config c = mft_config_default();
    mft_model M;
    mft_dyn_opts o = mft_dyn_opts_default();
    mft_dyn_history h;
    int st, bits[2 * MFT_MAX_MODULES], nb;
    char lab[20] = "-";
    apply(&c, v);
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

int main(int argc, char **argv)
{
    ex_progress prog;
    static const variant before = {"before", 1.0, MFT_CHAIN_LITERAL, MFT_CONFORM_EQ15};
    static const variant after = {"after", 2.0, MFT_CHAIN_CLAMPED, MFT_CONFORM_DEFAULT};
    static const variant eq15 = {"eq15", 2.0, MFT_CHAIN_CLAMPED, MFT_CONFORM_EQ15};
    static const variant lit2 = {"2piR_literal", 2.0, MFT_CHAIN_LITERAL, MFT_CONFORM_EQ15};
    static const variant cl1 = {"piR_clamped", 1.0, MFT_CHAIN_CLAMPED, MFT_CONFORM_EQ15};
    int rc = ex_check_args(argc, argv,
                           "usage: before_after [--quiet]   the figures the tube convention, the clamped chain\n"
                           "                                and the face gaps move, as key = value lines on stdout\n",
                           "--quiet");
    if (rc >= 0) return rc;
    printf("# written by build/before_after (make docs): before = H pi R + literal chain + Eq. 15, after = defaults,\n"
           "# eq15 = defaults + connector_form = MFT_CONFORM_EQ15 (Eq. 15 as written)\n");
    ex_progress_begin(&prog, "before/after", 12, ex_has_flag(argc, argv, "--quiet"));
    ramp(&before); ex_progress_step(&prog, 1);
    ramp(&after); ex_progress_step(&prog, 2);
    ramp(&lit2); ex_progress_step(&prog, 3);
    ramp(&eq15); ex_progress_step(&prog, 4);
    dyn(&before); ex_progress_step(&prog, 5);
    dyn(&after); ex_progress_step(&prog, 6);
    dyn(&eq15); ex_progress_step(&prog, 7);
    s11(&before); ex_progress_step(&prog, 8);
    s11(&cl1); ex_progress_step(&prog, 9);
    s11(&lit2); ex_progress_step(&prog, 10);
    s11(&after); ex_progress_step(&prog, 11);
    s11(&eq15); ex_progress_step(&prog, 12);
    ex_progress_end(&prog);
    return 0;
}
