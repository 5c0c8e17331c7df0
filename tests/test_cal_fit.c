/* test_cal_fit.c - the held-out score of the calibration loop at a snap
 * (docs/CALIBRATION.md section 4, "The held-out score at a snap").
 *
 *   cc -std=c99 -Wall -Wextra -Wpedantic -Werror -I. tests/test_cal_fit.c tests/mft_impl.c -lm && ./a.out
 *
 * Data: the library's own CFT model under displacement control (three
 * folds, a spinodal steep enough that the chain snaps: C_tot = 1/(Lc k2)
 * + 2/(Lc k1) > 0), one trial of 200 samples whose crosshead ramp puts the
 * snap between rows 99 and 100, inside the held-out block of rows 96..103
 * (docs/CALIBRATION.md section 4, "Split"), plus white noise. The
 * forward hook runs the same model without its fold states, so the same
 * fit scored without the rule; with it, the rows beside the snap (where
 * the fitted model, its k2 fixed by no training row, still runs down the
 * negative-stiffness segment at row 100) count against the nearer branch. */
#include "mft.h"
#include "tests/mft_test.h"
#include "tests/cal_forward.h"

#define N 200
static const double law_k[3] = {0.9, -0.6, 0.6}, law_b[2] = {0.2, 0.5};
static const double NOISE = 0.01; /* N */


/* a unit normal from a fixed LCG (Box-Muller) */
static double gauss(unsigned long long *s)
{
    double u1, u2;
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    u1 = ((double)(*s >> 11) + 0.5) / 9007199254740992.0;
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    u2 = ((double)(*s >> 11) + 0.5) / 9007199254740992.0;
    return sqrt(-2.0 * log(u1)) * cos(2.0 * 3.14159265358979323846 * u2);
}

/* the model's force along the ramp x_i = i dx; the row of its first snap */
static int ramp(double dx, double *x, double *t, double *F)
{
    mft_cft_model m;
    int i, j = -1;
    double drop = 0.0;
    memset(&m, 0, sizeof m);
    if (mft_law_trilinear(&m.law, law_k, law_b) != MFT_OK) return -1;
    m.folds = 3;
    m.R = 2.0;
    m.control = 1;
    for (i = 0; i < N; ++i) { x[i] = i * dx; t[i] = 0.1 * i; }
    if (mft_cft_simulate(&m, N, t, x, F, NULL) != MFT_OK) return -1;
    for (i = 1; i < N; ++i)
        if (F[i - 1] - F[i] > drop) drop = F[i - 1] - F[i];
    for (i = 1; i < N && j < 0; ++i) /* the first snap (a later fold snaps again) */
        if (F[i - 1] - F[i] > 0.5 * drop) j = i;
    return j;
}

static int load(mft_cal_data *d, const double *t, const double *x, const double *F)
{
    static char buf[N * 64 + 256];
    size_t L = 0;
    int i;
    L += (size_t)snprintf(buf + L, sizeof buf - L, "# structure: cft\n# folds: 3\n# R: 2\n# control: displacement\nt,F,u\n");
    for (i = 0; i < N; ++i) L += (size_t)snprintf(buf + L, sizeof buf - L, "%.17g,%.17g,%.17g\n", t[i], F[i], x[i]);
    return mft_cal_parse(d, buf, L, NULL);
}

static void test_snap_in_heldout_block(void)
{
    double x[N], t[N], F[N], Fd[N], xs[N], ts[N], Fs[N];
    unsigned long long s = 7;
    int j, i, rc, k, same = 1;
    mft_cal_data d;
    mft_cal_report on, hook;
    mft_cal_opts o = mft_cal_opts_default();
    /* where the chain snaps on a fine ramp, then the ramp that puts it
     * between rows 99 and 100 */
    j = ramp(0.005, xs, ts, Fs);
    EXPECT_MSG(j > 1 && Fs[j - 1] - Fs[j] > 0.2, "the chain snaps under displacement control (drop %.3g N at row %d)",
               j > 0 ? Fs[j - 1] - Fs[j] : 0.0, j);
    if (j <= 1) return;
    j = ramp(0.5 * (xs[j - 1] + xs[j]) / 99.5, x, t, F);
    EXPECT_MSG(j == 100, "the snap between rows 99 and 100 (row %d)", j);
    if (j != 100) return;
    for (i = 0; i < N; ++i) Fd[i] = F[i] + NOISE * gauss(&s);
    o.max_rounds = 1;
    o.screen = 1;
    rc = load(&d, t, x, Fd);
    EXPECT_MSG(rc == MFT_OK && mft_cal_run(&d, &o, &on) == MFT_OK, "run on the data (%s)", d.msg);
    o.forward = tc_cal_forward;
    EXPECT_MSG(rc == MFT_OK && mft_cal_run(&d, &o, &hook) == MFT_OK, "run through the forward hook");
    mft_cal_data_free(&d);
    for (k = 0; k < 3; ++k) same = same && on.law.k[k] == hook.law.k[k];
    printf("  held-out RMS of the baseline / noise: %.3f (%.3f without the rule, the same fit: %s)\n", on.rms_before / NOISE,
           hook.rms_before / NOISE, same ? "yes" : "no");
    /* the baselines are the same fit (the training rows, the start and the
     * model are the same; only the score of the held-out rows differs) */
    EXPECT_MSG(same && on.rms_before_sd >= 0.0, "the hooked model gives the same fit");
    EXPECT_MSG(hook.rms_before > 3.0 * NOISE, "without the rule the rows at the snap swamp the score (%.3g x the noise)",
               hook.rms_before / NOISE);
    EXPECT_MSG(on.rms_before < 0.5 * hook.rms_before, "with it they do not (%.3g x the noise)", on.rms_before / NOISE);
}

int main(void)
{
    printf("held-out score at a snap\n");
    test_snap_in_heldout_block();
    return mft_test_report();
}
