/* hello.c - the smallest complete mft.h program (the README snippet).
 *
 *   cc -std=c99 -O2 -I. examples/hello.c -o hello -lm && ./hello
 *
 * Builds the Table S1 MFT, ramps the axial end force from 0 to 2.5 N in 64
 * quasi-static steps and prints where the circular folds snap open.
 */
#define MFT_IMPLEMENTATION /* in exactly one .c file */
#include "mft.h"
#include <stdio.h>
#include <string.h>

int main(void)
{
    mft_config cfg = mft_config_default(); /* Table S1 + the documented choices */
    mft_model model;
    mft_qs_opts qs;
    mft_history h;
    char msg[256];
    int st, i, snapped = 0;

    if (mft_model_init(&model, &cfg, msg, sizeof msg) != MFT_OK) { fprintf(stderr, "%s\n", msg); return 1; }

    memset(&qs, 0, sizeof qs);  /* zero fields take their documented defaults */
    qs.nsteps = 64;
    qs.load_end.Fz = 2.5;       /* N, axial end force at the end of the ramp */
    if (mft_history_alloc(&h, &model, MFT_CONTROL_FORCE, qs.nsteps + 1) != MFT_OK) return 1;
    st = mft_quasistatic(&model, &qs, &h, NULL); /* converged records are kept even if st < 0 */
    printf("%s: %d records, end uz = %.3f mm at F = %.3f N\n", mft_result_string(st), h.count,
           h.rec[h.count - 1].end.uz, h.rec[h.count - 1].load.Fz);

    for (i = 1; i < h.count; ++i) /* the snap: the largest jump of the end displacement */
        if (h.rec[i].end.uz - h.rec[i - 1].end.uz > 1.0) {
            printf("snap between F = %.4f and %.4f N: uz %.3f -> %.3f mm\n", h.rec[i - 1].load.Fz, h.rec[i].load.Fz,
                   h.rec[i - 1].end.uz, h.rec[i].end.uz);
            snapped = 1;
            break;
        }
    mft_history_free(&h);
    return st == MFT_OK && snapped ? 0 : 1;
}
