/* test_admissible.c - the drivers refuse an accepted step that is not
 * admissible (docs/MODEL.md §8b): rotations beyond a quarter turn, jumps
 * beyond the per-step bound, non-finite energy. They stop with
 * MFT_ERR_INADMISSIBLE and keep the history up to the last admissible step.
 * Cases: (1) the literal S7 (D/E contact on) on the reading that found it
 * (literal chain, H = pi R, Eq. 15 as written): the Newton iterate of the 0.15 N step converges
 * to a "state" with rotations ~2e5 rad, which a driver used to store as
 * converged and stable; (2) an end moment ramped past the quarter turn,
 * under the quasi-static and the dynamic driver. */
#include "mft.h"
#include "tests/mft_test.h"
#include "tests/test_common.h"

static double max_rot(const mft_model *M, const double *x)
{
    double mx = 0.0;
    int m;
    for (m = 0; m < M->N; ++m) mx = fmax(mx, fmax(fabs(x[3 * m + 1]), fabs(x[3 * m + 2])));
    return mx;
}

int main(void)
{
    printf("test_admissible (mft %s)\n", mft_version());
    TEST_SECTION("literal S7 (D/E contact on), literal chain, H = pi R: the 0.15 N step is refused");
    {
        mft_config c = mft_config_default();
        mft_model M;
        mft_qs_opts o;
        mft_history h;
        int s, st;
        double worst = 0.0, r[256], rmax = 0.0;
        c.contact_de = MFT_CONTACT_DE_ON;
        c.chain = MFT_CHAIN_LITERAL;
        c.H_factor = 1.0;
        c.connector_form = MFT_CONFORM_EQ15; /* the literal SI: Eq. 15 as written */
        EXPECT_EQ_INT(mft_model_init(&M, &c, NULL, 0), MFT_OK);
        memset(&o, 0, sizeof o);
        o.nsteps = 32;
        o.load_end.Fz = 1.6;
        o.stability = 1;
        mft_history_alloc(&h, &M, MFT_CONTROL_FORCE, o.nsteps + 1);
        st = mft_quasistatic(&M, &o, &h, NULL);
        printf("   status %s, %d records kept, failed step %d\n", mft_result_string(st), h.count, h.failed_step);
        EXPECT_EQ_INT(st, MFT_ERR_INADMISSIBLE);
        EXPECT_EQ_INT(h.status, MFT_ERR_INADMISSIBLE);
        EXPECT_EQ_INT(h.failed_step, 3); /* 0.15 N */
        EXPECT_EQ_INT(h.count, 3);       /* 0, 0.05, 0.10 N kept */
        EXPECT_TRUE(strstr(h.msg, "not admissible") != NULL); /* the message says why */
        for (s = 0; s < h.count; ++s) {
            int i;
            worst = fmax(worst, max_rot(&M, h.rec[s].x));
            mft_residual(&M, &h.rec[s].load, h.rec[s].x, r, NULL);
            for (i = 0; i < h.nx; ++i) rmax = fmax(rmax, fabs(r[i]));
        }
        printf("   kept records: max rotation %.3g rad, max residual %.2e\n", worst, rmax);
        EXPECT_TRUE(worst < 0.01);
        EXPECT_TRUE(rmax < 1e-8);
        mft_history_free(&h);
    }
    TEST_SECTION("end moment ramped past a quarter turn: both drivers stop at the first inadmissible step");
    {
        mft_config c = mft_config_default();
        mft_model M;
        int s, st;
        c.n_modules = 2;
        EXPECT_EQ_INT(mft_model_init(&M, &c, NULL, 0), MFT_OK);
        {
            mft_qs_opts o;
            mft_history h;
            double worst = 0.0;
            memset(&o, 0, sizeof o);
            o.nsteps = 40;
            o.load_end.M = -8000.0;
            mft_history_alloc(&h, &M, MFT_CONTROL_FORCE, o.nsteps + 1);
            st = mft_quasistatic(&M, &o, &h, NULL);
            for (s = 0; s < h.count; ++s) worst = fmax(worst, max_rot(&M, h.rec[s].x));
            printf("   quasi-static: %s after %d records (M = %.0f N mm), largest kept rotation %.3f rad\n",
                   mft_result_string(st), h.count, h.count ? h.rec[h.count - 1].load.M : 0.0, worst);
            EXPECT_EQ_INT(st, MFT_ERR_INADMISSIBLE);
            EXPECT_EQ_INT(h.failed_step, h.count);
            EXPECT_TRUE(h.count > 5 && h.count < o.nsteps + 1);
            EXPECT_TRUE(worst <= 0.5 * TC_PI && worst > 1.0);
            mft_history_free(&h);
        }
        {
            mft_dyn_opts o = mft_dyn_opts_default();
            mft_dyn_history h;
            double worst = 0.0;
            o.t_end = 1.0;
            o.n_out = 20;
            o.load_end.M = -8000.0;
            mft_dyn_history_alloc(&h, &M, MFT_CONTROL_FORCE, o.n_out + 1);
            st = mft_dynamic(&M, &o, &h, NULL);
            for (s = 0; s < h.count; ++s) worst = fmax(worst, max_rot(&M, h.rec[s].x));
            printf("   dynamic: %s at t = %.4f s after %d records, largest kept rotation %.3f rad\n", mft_result_string(st),
                   h.failed_t, h.count, worst);
            EXPECT_EQ_INT(st, MFT_ERR_INADMISSIBLE);
            EXPECT_EQ_INT(h.status, MFT_ERR_INADMISSIBLE);
            EXPECT_TRUE(strstr(h.msg, "not admissible") != NULL);
            EXPECT_TRUE(h.failed_t > 0.0 && h.count > 2 && h.count < o.n_out + 1);
            EXPECT_TRUE(worst <= 0.5 * TC_PI);
            mft_dyn_history_free(&h);
        }
    }
    return mft_test_report();
}
