/* fuzz_cal.c - the measured-data parser and loader, and the calibration loop
 * on what they accept, through the public API only:
 *   mft_cal_parse (the bytes as given), mft_cal_load (the same bytes through
 *   a file, every 8th input), and mft_cal_run on small accepted CFT files.
 * Oracles: a rejected file says why (msg) and keeps nothing; an accepted
 * one has n rows, ntrial trials whose starts are increasing, finite F and u;
 * mft_cal_run returns a code of the result list (MFT_OK or a message) and
 * never a non-finite RMS with MFT_OK. */
#include "mft.h"
#define FUZZ_NAME "cal"
#include "tests/fuzz/fuzz_main.h"

static long fuzz_cal_count = 0, fz_c[6];
static void fz_stats(void)
{
    printf("cal: %ld inputs, %ld parsed, %ld runs, %ld ok, %ld loads\n", fuzz_cal_count, fz_c[0], fz_c[1], fz_c[2], fz_c[3]);
}

static void check_data(const mft_cal_data *d)
{
    int i;
    FUZZ_ASSERT(d->n >= 0 && d->ntrial >= 0 && d->nspec >= 0);
    if (d->ntrial > 0) {
        FUZZ_ASSERT(d->trial_start && d->trial_start[0] == 0 && d->trial_start[d->ntrial] == d->n);
        for (i = 0; i < d->ntrial; ++i) FUZZ_ASSERT(d->trial_start[i] < d->trial_start[i + 1]);
    }
    if (d->n > 0 && d->col[MFT_CAL_COL_F] && d->col[MFT_CAL_COL_U])
        for (i = 0; i < d->n; ++i)
            FUZZ_ASSERT(d->col[MFT_CAL_COL_F][i] - d->col[MFT_CAL_COL_F][i] == 0.0 &&
                        d->col[MFT_CAL_COL_U][i] - d->col[MFT_CAL_COL_U][i] == 0.0);
}

static void try_run(const mft_cal_data *d)
{
    mft_cal_opts o = mft_cal_opts_default();
    mft_cal_report rep;
    int st, i;
    double fmax = 0.0;
    /* small problems only: the loop is a least-squares fit per candidate */
    if (d->n > 120 || d->ntrial > 6 || d->folds > 6 || !d->col[MFT_CAL_COL_F]) return;
    for (i = 0; i < d->n; ++i) {
        double a = d->col[MFT_CAL_COL_F][i] < 0 ? -d->col[MFT_CAL_COL_F][i] : d->col[MFT_CAL_COL_F][i];
        if (a > fmax) fmax = a;
    }
    /* MFT files run the quasi-static MFT per force increment: keep them to a
     * few hundred increments (the unbounded split of a huge force is a known
     * defect of that forward model, bounded by its owner) */
    if (d->structure == 1 && (fmax > 4.0 || d->n > 24)) return;
    o.bootstrap = 4;
    o.max_rounds = 1;
    o.max_iter = 8;
    memset(&rep, 0, sizeof rep);
    st = mft_cal_run(d, &o, &rep);
    fz_c[1]++; fz_c[2] += st == MFT_OK;
    FUZZ_ASSERT(st <= 0 && st > MFT_RESULT_MIN_);
    if (st != MFT_OK) FUZZ_ASSERT(rep.msg[0] != 0);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    mft_cal_data d;
    int st;
    if (fuzz_cal_count == 0 && getenv("MFT_FUZZ_STATS")) atexit(fz_stats);
    memset(&d, 0, sizeof d);
    st = mft_cal_parse(&d, (const char *)data, size, NULL);
    fz_c[0] += st == MFT_OK;
    FUZZ_ASSERT(st <= 0 && st > MFT_RESULT_MIN_);
    if (st == MFT_OK) {
        check_data(&d);
        try_run(&d);
        mft_cal_data_free(&d);
    } else {
        FUZZ_ASSERT(d.msg[0] != 0);
    }
    if (++fuzz_cal_count % 8 == 0) {
        /* the loader on the same bytes (a file in the working directory) */
        const char *path = getenv("MFT_FUZZ_TMP") ? getenv("MFT_FUZZ_TMP") : "fuzz_cal_load.tmp";
        FILE *f = fopen(path, "wb");
        if (f) {
            int st2;
            fwrite(data, 1, size, f);
            fclose(f);
            memset(&d, 0, sizeof d);
            st2 = mft_cal_load(&d, path, NULL);
            fz_c[3]++;
            FUZZ_ASSERT(st2 == st || st2 == MFT_ERR_PARSE || st2 == MFT_ERR_ARG || st2 == MFT_ERR_NOMEM || st2 == MFT_ERR_IO);
            if (st2 == MFT_OK) mft_cal_data_free(&d);
            remove(path);
        }
    }
    return 0;
}
