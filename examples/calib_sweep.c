/* calib_sweep.c - detection rates of the calibration loop on data drawn
 * from the whole protocol family of examples/gen_data.h: for each control
 * mode and each hidden effect (the seven library candidates, clean data,
 * and three effects outside the library: a load-cell drift, a temperature
 * cycle, open-branch stiffening) run N seeds, score every run with
 * examples/cal_score.h and print
 *   - per effect and control mode: how often the effect is named (library
 *     effects), nothing is added (clean), or "unexplained" is reported
 *     (outside effects); the held-out rms_after / noise (mean, worst); the
 *     share of runs whose law lies within 3 reported SD;
 *   - false positives on clean data: runs that added an effect or called
 *     clean data unexplained.
 *
 *   cc -std=c99 -O2 -I. examples/calib_sweep.c -o calib_sweep -lm
 *   ./calib_sweep [N=4] [first seed=1] [-v] [-s10]
 *
 * -v prints one line per run; -s10 draws the force-controlled files from
 * the S10 protocol as the SI states it (gen_family_s10) instead. The family is the default one narrowed to
 * 2-4 specimens, 1-3 trials each and at most 4000 samples per file, so one
 * run takes seconds.
 */
#define MFT_IMPLEMENTATION
#include "mft.h"
#include "cal_score.h"

int main(int argc, char **argv)
{
    int N = argc > 1 ? atoi(argv[1]) : 4, verbose = 0, s10 = 0, ctrl, e, s, i;
    unsigned long long seed0 = argc > 2 ? strtoull(argv[2], NULL, 10) : 1;
    int cnt[2][GEN_FX_COUNT], ok[2][GEN_FX_COUNT], verd[2][GEN_FX_COUNT], failed[2][GEN_FX_COUNT], lawok[2][GEN_FX_COUNT], rmsok[2][GEN_FX_COUNT];
    double rsum[2][GEN_FX_COUNT], rmax[2][GEN_FX_COUNT], secs = 0.0;
    int fp_added[2] = {0, 0}, fp_unexpl[2] = {0, 0};
    for (i = 1; i < argc; ++i) {
        if (!strcmp(argv[i], "-v")) verbose = 1;
        if (!strcmp(argv[i], "-s10")) s10 = 1;
    }
    if (N < 1) N = 1;
    memset(cnt, 0, sizeof cnt); memset(ok, 0, sizeof ok); memset(verd, 0, sizeof verd); memset(failed, 0, sizeof failed);
    memset(lawok, 0, sizeof lawok); memset(rmsok, 0, sizeof rmsok); memset(rsum, 0, sizeof rsum); memset(rmax, 0, sizeof rmax);
    for (ctrl = 0; ctrl < (s10 ? 1 : 2); ++ctrl)
        for (e = 0; e < GEN_FX_COUNT; ++e)
            for (s = 0; s < N; ++s) {
                gen_family fam = s10 ? gen_family_s10() : gen_family_default();
                gen_protocol p;
                gen_dataset d;
                cal_score sc;
                char line[600];
                unsigned long long seed = seed0 + (unsigned long long)(100000 * ctrl + 1000 * e + s);
                fam.control = ctrl;
                fam.effect = e;
                if (!s10) {
                    fam.spec_min = 2; fam.spec_max = 4;
                    fam.tps_min = 1; fam.tps_max = 3;
                    fam.max_samples = 4000;
                }
                if (gen_draw(&p, seed, &fam) || gen_run(&p, &fam, &d)) { --s; ++seed0; continue; } /* redraw */
                cal_score_case(&p, &d, NULL, &sc, NULL);
                gen_dataset_free(&d);
                secs += sc.secs;
                cnt[ctrl][e]++;
                if (!sc.ran) failed[ctrl][e]++;
                if (sc.pass) ok[ctrl][e]++;
                if (sc.ran && (GEN_FX_IN_LIBRARY(e) ? sc.named : e == GEN_FX_NONE ? sc.clean_ok : sc.unexplained)) verd[ctrl][e]++;
                if (sc.ran && sc.law_ok) lawok[ctrl][e]++;
                if (sc.ran && sc.rms_ok) rmsok[ctrl][e]++;
                if (sc.ran) { rsum[ctrl][e] += sc.ratio; if (sc.ratio > rmax[ctrl][e]) rmax[ctrl][e] = sc.ratio; }
                if (e == GEN_FX_NONE && sc.ran) { fp_added[ctrl] += sc.n_added > 0; fp_unexpl[ctrl] += sc.unexplained; }
                if (verbose) { cal_score_line(&p, &sc, line, sizeof line); printf("%s\n", line); fflush(stdout); }
            }
    printf("\n%-13s %-6s %4s %7s %6s %6s %8s %8s %6s %6s\n", "hidden", "ctrl", "runs", "verdict", "right", "failed", "rms/sd", "worst", "rms_ok",
           "law_ok");
    for (ctrl = 0; ctrl < 2; ++ctrl)
        for (e = 0; e < GEN_FX_COUNT; ++e) {
            int ran = cnt[ctrl][e] - failed[ctrl][e];
            printf("%-13s %-6s %4d %7d %6d %6d %8.2f %8.2f %6d %6d\n", gen_fx_names[e], ctrl ? "disp" : "force", cnt[ctrl][e],
                   verd[ctrl][e], ok[ctrl][e], failed[ctrl][e], ran ? rsum[ctrl][e] / ran : 0.0, rmax[ctrl][e], rmsok[ctrl][e], lawok[ctrl][e]);
        }
    printf("\nverdict: library effect named (or in a tie group), clean data left clean, outside effect unexplained;\n"
           "right: library effect named (or tied with one named) with rms_after <= 1.2 noise and law within 3 SD;\n"
           "       none: nothing added, nothing unexplained, same rms and law criteria; drift/temperature/stiffening:\n"
           "       reported unexplained. failed: mft_cal_run refused the file. rms/sd: mean held-out rms_after over\n"
           "       the true noise SD of the measured channel (runs that ran).\n");
    for (ctrl = 0; ctrl < 2; ++ctrl)
        printf("false positives on clean data (%s control): %d of %d runs added an effect, %d called it unexplained\n",
               ctrl ? "displacement" : "force", fp_added[ctrl], cnt[ctrl][GEN_FX_NONE] - failed[ctrl][GEN_FX_NONE],
               fp_unexpl[ctrl]);
    printf("CPU %.1f s in the loop\n", secs);
    return 0;
}
