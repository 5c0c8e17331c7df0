/* calib_sweep.c - detection rates of the calibration loop over generator
 * seeds: for every hidden effect (the seven candidates, none, and two
 * outside the list) run gen_data + mft_cal_run for N seeds and count how
 * often the loop names the hidden effect first, how often it adds
 * anything to clean data, and how often an outside effect is reported
 * unexplained.
 *
 *   cc -std=c99 -O2 -I. examples/calib_sweep.c -o calib_sweep -lm
 *   ./calib_sweep [N=5] [specimens=3] [force step dF=0.06]
 */
#define MFT_IMPLEMENTATION
#define GEN_DATA_NO_MAIN
#include "gen_data.c"
#include <time.h>

int main(int argc, char **argv)
{
    static const char *const cases[10] = {"damping", "friction", "gravity", "rest_offset", "compliance",
                                          "creep", "sensor_offset", "none", "stiffening", "periodic"};
    int N = argc > 1 ? atoi(argv[1]) : 5, J = argc > 2 ? atoi(argv[2]) : 3, k, s;
    double dF = argc > 3 ? atof(argv[3]) : 0.06;
    printf("%-14s %5s %7s %7s %9s %9s %9s %6s\n", "hidden", "runs", "right", "unexpl", "before", "after/sd",
           "worst", "s/run");
    for (k = 0; k < 10; ++k) {
        int right = 0, unexpl = 0;
        double sb = 0, sa = 0, worst = 0, secs = 0;
        for (s = 0; s < N; ++s) {
            gen_config c = gen_default();
            char *csv, *truth;
            mft_cal_data d;
            mft_cal_report rep;
            clock_t t0 = clock();
            c.effect = cases[k];
            c.specimens = J;
            c.dF = dF;
            c.seed = 1000 + 17 * (unsigned long long)s + (unsigned long long)k;
            if (gen_make(&c, &csv, &truth) || mft_cal_parse(&d, csv, strlen(csv), NULL)) return 1;
            free(csv);
            free(truth);
            if (mft_cal_run(&d, NULL, &rep) != MFT_OK) { printf("run failed: %s\n", rep.message); return 1; }
            mft_cal_data_free(&d);
            secs += (double)(clock() - t0) / CLOCKS_PER_SEC;
            if (k < 7) right += rep.n_added >= 1 && rep.effects_added[0] == k;
            else if (k == 7) right += rep.n_added == 0;
            unexpl += rep.unexplained;
            sb += rep.rms_before / c.noise_sd;
            sa += rep.rms_after / c.noise_sd;
            if (rep.rms_after / c.noise_sd > worst) worst = rep.rms_after / c.noise_sd;
        }
        printf("%-14s %5d %7d %7d %8.2fx %8.2fx %8.2fx %6.1f\n", cases[k], N, right, unexpl, sb / N, sa / N, worst, secs / N);
        fflush(stdout);
    }
    printf("right: hidden effect named first (none: no effect added; outside effects: n/a)\n"
           "before/after: mean held-out RMS over runs in units of the generator noise SD; worst: largest after\n");
    return 0;
}
