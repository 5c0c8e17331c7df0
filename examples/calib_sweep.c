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
 *   ./calib_sweep [N=4] [first seed=1] [-v] [-s10] [--md FILE] [--quiet]
 *
 * -v prints one line per run; -s10 draws the force-controlled files from
 * the S10 protocol as the SI states it (gen_family_s10) instead; --md
 * writes the table and the false-positive lines as Markdown (make docs:
 * docs/calib_sweep.md, which README carries verbatim); a progress line
 * (runs done, time left) goes to stderr unless --quiet. The family is the
 * default one narrowed to 2-4 specimens, 1-3 trials each and at most 4000
 * samples per file, so one run takes seconds.
 */
#if !defined(_WIN32) && !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L /* isatty: a progress line rewritten in place on a terminal */
#endif
#define MFT_IMPLEMENTATION
#include "mft.h"
#include "cal_score.h"
#include "mft_svg.h"

/* counts per control mode and hidden effect */
typedef struct sweep_tally {
    int    cnt, verd, ok, failed, lawok, rmsok;
    double rsum, rmax;
} sweep_tally;

static void tally_add(sweep_tally *t, int effect, const cal_score *sc)
{
    t->cnt++;
    if (!sc->ran) { t->failed++; return; }
    if (sc->pass) t->ok++;
    if (GEN_FX_IN_LIBRARY(effect) ? sc->named : effect == GEN_FX_NONE ? sc->clean_ok : sc->unexplained) t->verd++;
    t->lawok += sc->law_ok;
    t->rmsok += sc->rms_ok;
    t->rsum += sc->ratio;
    if (sc->ratio > t->rmax) t->rmax = sc->ratio;
}

/* the table as text (md = 0) or Markdown (md = 1) */
static void print_table(FILE *f, int md, sweep_tally (*T)[GEN_FX_COUNT], const int fp_added[2], const int fp_unexpl[2], int N,
                        unsigned long long seed0, int s10)
{
    int ctrl, e;
    if (md)
        fprintf(f, "<!-- written by build/calib_sweep %d %llu%s --md (make docs); do not edit -->\n"
                   "| hidden effect | control | runs | verdict right | all criteria | refused | rms_after / noise, mean | worst |\n"
                   "|---|---|---|---|---|---|---|---|\n", N, seed0, s10 ? " -s10" : "");
    else
        fprintf(f, "\n%-13s %-6s %4s %7s %6s %6s %8s %8s %6s %6s\n", "hidden", "ctrl", "runs", "verdict", "right", "failed",
                "rms/sd", "worst", "rms_ok", "law_ok");
    for (ctrl = 0; ctrl < (s10 ? 1 : 2); ++ctrl)
        for (e = 0; e < GEN_FX_COUNT; ++e) {
            const sweep_tally *t = &T[ctrl][e];
            int ran = t->cnt - t->failed;
            double mean = ran ? t->rsum / ran : 0.0;
            if (md)
                fprintf(f, "| %s | %s | %d | %d | %d | %d | %.2f | %.2f |\n", gen_fx_names[e], ctrl ? "displacement" : "force",
                        t->cnt, t->verd, t->ok, t->failed, mean, t->rmax);
            else
                fprintf(f, "%-13s %-6s %4d %7d %6d %6d %8.2f %8.2f %6d %6d\n", gen_fx_names[e], ctrl ? "disp" : "force", t->cnt,
                        t->verd, t->ok, t->failed, mean, t->rmax, t->rmsok, t->lawok);
        }
    if (!md)
        fprintf(f, "\nverdict: library effect named (or in a tie group), clean data left clean, outside effect unexplained;\n"
                   "right: library effect named (or tied with one named) with rms_after <= 1.2 noise and law within 3 SD;\n"
                   "       none: nothing added, nothing unexplained, same rms and law criteria; drift/temperature/stiffening:\n"
                   "       reported unexplained. failed: mft_cal_run refused the file. rms/sd: mean held-out rms_after over\n"
                   "       the true noise SD of the measured channel (runs that ran).\n");
    else
        fprintf(f, "\n");
    for (ctrl = 0; ctrl < (s10 ? 1 : 2); ++ctrl)
        fprintf(f, "%sfalse positives on clean data (%s control): %d of %d runs added an effect, %d called it unexplained\n",
                md ? "- " : "", ctrl ? "displacement" : "force", fp_added[ctrl], T[ctrl][GEN_FX_NONE].cnt - T[ctrl][GEN_FX_NONE].failed,
                fp_unexpl[ctrl]);
}

int main(int argc, char **argv)
{
    int N = 4, npos = 0, verbose = 0, s10 = 0, quiet = 0, ctrl, e, s, i, done = 0;
    unsigned long long seed0 = 1, first_seed;
    const char *md = NULL;
    static sweep_tally T[2][GEN_FX_COUNT];
    double secs = 0.0;
    int fp_added[2] = {0, 0}, fp_unexpl[2] = {0, 0};
    ex_progress pr;
    static const char usage[] = "usage: calib_sweep [N=4] [first seed=1] [-v] [-s10] [--md FILE] [--quiet]\n";
    if ((i = ex_check_args(argc, argv, usage, "-v -s10 --quiet --md=")) >= 0) return i;
    for (i = 1; i < argc; ++i) {
        if (!strcmp(argv[i], "-v")) verbose = 1;
        else if (!strcmp(argv[i], "-s10")) s10 = 1;
        else if (!strcmp(argv[i], "--quiet")) quiet = 1;
        else if (!strcmp(argv[i], "--md") && i + 1 < argc) md = argv[++i];
        else if (argv[i][0] != '-' && npos == 0) { N = atoi(argv[i]); ++npos; }
        else if (argv[i][0] != '-' && npos == 1) { seed0 = strtoull(argv[i], NULL, 10); ++npos; }
        else {
            fputs(usage, stderr);
            return 2;
        }
    }
    if (N < 1) N = 1;
    first_seed = seed0;
    ex_progress_begin(&pr, "calib_sweep: runs", (s10 ? 1 : 2) * GEN_FX_COUNT * N, quiet);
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
                tally_add(&T[ctrl][e], e, &sc);
                if (e == GEN_FX_NONE && sc.ran) { fp_added[ctrl] += sc.n_added > 0; fp_unexpl[ctrl] += sc.unexplained; }
                if (verbose) { cal_score_line(&p, &sc, line, sizeof line); printf("%s\n", line); fflush(stdout); }
                ex_progress_step(&pr, ++done);
            }
    ex_progress_end(&pr);
    print_table(stdout, 0, T, fp_added, fp_unexpl, N, first_seed, s10);
    printf("CPU %.1f s in the loop\n", secs);
    if (md) {
        FILE *f = fopen(md, "w");
        if (!f) { fprintf(stderr, "calib_sweep: cannot write %s\n", md); return 1; }
        print_table(f, 1, T, fp_added, fp_unexpl, N, first_seed, s10);
        if (fclose(f)) return 1;
        printf("table: %s\n", md);
    }
    return 0;
}
