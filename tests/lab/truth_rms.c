/* truth_rms.c - a diagnostic for tests/lab/run_lab.py: the library's CFT
 * forward model (mft_cft_simulate) run with the TRUE per-specimen laws and
 * the true hidden effect of a labgen.py draw, along the measured history of
 * every trial (the start state that fits the first samples best, as the fit
 * chooses it), and the RMS of measured - model in the measured channel over
 * the true noise SD. About 1 means the library's model describes the draw
 * (a worse rms_after is then the fit's doing); well above 1 means the model
 * lacks what the draw holds (drift, an outside effect) or the two
 * simulations part, e.g. a snap one sample apart.
 *
 *   cc -std=c99 -O2 -I. tests/lab/truth_rms.c -o build/lab_truth_rms -lm
 *   build/lab_truth_rms TRUTH.txt FILES... [--columns ..] [--sign ..] [--setup ..] [-v]
 *
 * prints "truth_rms/noise X robust Y" (and with -v one line per trial), or
 * "truth_rms/noise n/a: reason"; Y = 1.4826 x the median absolute residual
 * over the noise SD, blind to a few samples at snaps that the two
 * simulations place one sample apart (the recorded force is noisy, so the
 * snap of the measured history can fall a sample early or late). */
#define MFT_IMPLEMENTATION
#include "mft.h"
#include <stdio.h>

#define TR_MAXSPEC 64

typedef struct truth {
    double law[TR_MAXSPEC][5], noise_sd, eff[MFT_CAL_P_COUNT];
    int nspec;
} truth;

static int read_truth(const char *path, truth *T)
{
    FILE *fp = fopen(path, "r");
    char line[512];
    memset(T, 0, sizeof *T);
    if (!fp) return 1;
    while (fgets(line, sizeof line, fp)) {
        int j;
        double v[5], x;
        if (sscanf(line, "specimen_%d_law = %lf %lf %lf %lf %lf", &j, v, v + 1, v + 2, v + 3, v + 4) == 6 && j >= 1 &&
            j <= TR_MAXSPEC) {
            memcpy(T->law[j - 1], v, sizeof v);
            if (j > T->nspec) T->nspec = j;
        } else if (sscanf(line, "noise_sd = %lf", &x) == 1) T->noise_sd = x;
        else if (sscanf(line, "compliance_C = %lf", &x) == 1) T->eff[MFT_CAL_P_COMPLIANCE] = x;
        else if (sscanf(line, "friction_Ff = %lf", &x) == 1) T->eff[MFT_CAL_P_FRICTION] = x;
        else if (sscanf(line, "sensor_offset_d0 = %lf", &x) == 1) T->eff[MFT_CAL_P_SENSOR_OFFSET] = x;
        else if (sscanf(line, "creep_kv = %lf", &x) == 1) T->eff[MFT_CAL_P_CREEP_K] = x;
        else if (sscanf(line, "creep_tau = %lf", &x) == 1) T->eff[MFT_CAL_P_CREEP_TAU] = x;
    }
    fclose(fp);
    return T->nspec == 0 || !(T->noise_sd > 0.0);
}

static int cmp_dbl(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* sum of squared residuals of trial tr under the true model, best start
 * state; the absolute residuals of that start go to absr (n) */
static int trial_ss(const mft_cal_data *d, const truth *T, int tr, double *ss, double *absr)
{
    int a = d->trial_start[tr], n = d->trial_start[tr + 1] - a, sp = d->spec_id[d->trial_spec[tr]], so, i, rc = 1;
    const double *in = d->col[d->control ? MFT_CAL_COL_U : MFT_CAL_COL_F] + a;
    const double *meas = d->col[d->control ? MFT_CAL_COL_F : MFT_CAL_COL_U] + a;
    const double *t = d->col[MFT_CAL_COL_T] ? d->col[MFT_CAL_COL_T] + a : NULL;
    double *y = (double *)malloc(sizeof(double) * (size_t)n), best = HUGE_VAL;
    mft_cft_model m;
    if (!y || sp < 1 || sp > T->nspec) { free(y); return 1; }
    memset(&m, 0, sizeof m);
    if (mft_law_trilinear(&m.law, T->law[sp - 1], T->law[sp - 1] + 3)) { free(y); return 1; }
    m.folds = d->folds;
    m.control = d->control;
    m.R = d->R;
    m.stepwise = d->trial_stepwise[tr]; /* the file's command key, as the fit reads it */
    memcpy(m.effect, T->eff, sizeof m.effect);
    for (so = 0; so <= d->folds; ++so) {
        double s = 0.0;
        m.start_open = so;
        if (mft_cft_simulate(&m, n, t, in, y, NULL) != MFT_OK) continue;
        for (i = 0; i < n; ++i) s += (meas[i] - y[i]) * (meas[i] - y[i]);
        if (s < best) {
            best = s;
            for (i = 0; i < n; ++i) absr[i] = fabs(meas[i] - y[i]);
        }
        rc = 0;
    }
    free(y);
    *ss = best;
    return rc;
}

int main(int argc, char **argv)
{
    truth T;
    mft_cal_data d;
    mft_cal_read_opts ro;
    const char *paths[256];
    int i, np = 0, verbose = 0, tr, cnt = 0;
    double ss = 0.0, *absr;
    memset(&ro, 0, sizeof ro);
    if (argc < 3 || read_truth(argv[1], &T)) { printf("truth_rms/noise n/a: cannot read the truth file\n"); return 1; }
    for (i = 2; i < argc; ++i) {
        if (!strcmp(argv[i], "--columns") && i + 1 < argc) ro.columns = argv[++i];
        else if (!strcmp(argv[i], "--sign") && i + 1 < argc) ro.sign = argv[++i];
        else if (!strcmp(argv[i], "--setup") && i + 1 < argc) ro.setup = argv[++i];
        else if (!strcmp(argv[i], "-v")) verbose = 1;
        else if (np < 256) paths[np++] = argv[i];
    }
    if (mft_cal_load_files(&d, np, paths, &ro, NULL)) { printf("truth_rms/noise n/a: %s\n", d.msg); return 1; }
    absr = (double *)malloc(sizeof(double) * (size_t)d.n);
    for (tr = 0; tr < d.ntrial && absr; ++tr) {
        double s;
        int n = d.trial_start[tr + 1] - d.trial_start[tr];
        if (trial_ss(&d, &T, tr, &s, absr + cnt)) continue;
        ss += s;
        cnt += n;
        if (verbose) printf("trial %d (specimen %d, %d rows): rms/noise %.3f\n", tr + 1, d.spec_id[d.trial_spec[tr]], n,
                            sqrt(s / n) / T.noise_sd);
    }
    if (cnt) {
        qsort(absr, (size_t)cnt, sizeof(double), cmp_dbl);
        printf("truth_rms/noise %.4f robust %.4f\n", sqrt(ss / cnt) / T.noise_sd,
               1.4826 * absr[cnt / 2] / T.noise_sd);
    } else printf("truth_rms/noise n/a: no trial simulated\n");
    free(absr);
    mft_cal_data_free(&d);
    return 0;
}
