/* cal_forward.h - a forward model passed in through mft_cal_opts.forward
 * that is the library's CFT model (mft_cft_simulate) on the data's own set-up:
 * the folds, R, control mode (the input column is F under force control,
 * u under displacement control) and gravity of d. Tests use it to check the
 * hook reproduces the built-in model, and to score a fit without the
 * built-in model's own extras (include after mft.h). */
#ifndef MFT_TEST_CAL_FORWARD_H
#define MFT_TEST_CAL_FORWARD_H
#include <string.h>

static int tc_cal_forward(void *user, const mft_cal_data *d, int trial, const mft_law *law, double force_scale,
                          const double effect[MFT_CAL_P_COUNT], double *out)
{
    mft_cft_model m;
    int a = d->trial_start[trial];
    (void)user;
    memset(&m, 0, sizeof m);
    m.law = *law;
    m.folds = d->folds;
    m.R = d->R;
    m.control = d->control;
    m.force_scale = force_scale;
    m.gravity_sign = d->gravity == MFT_CAL_GRAVITY_FREE_END_DOWN ? 1.0 : d->gravity == MFT_CAL_GRAVITY_FREE_END_UP ? -1.0 : 0.0;
    memcpy(m.effect, effect, sizeof m.effect);
    return mft_cft_simulate(&m, d->trial_start[trial + 1] - a, d->col[MFT_CAL_COL_T] + a,
                            d->col[d->control ? MFT_CAL_COL_U : MFT_CAL_COL_F] + a, out, NULL);
}
#endif
