/* test_assembly.c - the augmented residual and its Jacobian (section 9).
 *
 * Full Jacobian against central finite differences of the residual at random
 * states (force and displacement control, with loads, D/E contact on and off,
 * several connector/handedness patterns); q = 0 is an equilibrium of the
 * unloaded structure; internal energy equals the work of the end force along
 * a quasi-static ramp below the snap. Jacobian metric: |Ja - Jfd| /
 * max(|Ja|, |Jfd|, 1e-3 * largest |entry| of the row, 1e-6), bound 1e-6. */
#include "mft.h"
#include "tests/mft_test.h"
#include "tests/test_common.h"

#define NX 80
static double Ja[NX * NX], Jf[NX * NX], Je[NX * NX]; /* analytic, FD, FD error estimate */

static double jac_check(const mft_model *M, const mft_load *ld, const double *x0, int *wi, int *wk)
{
    int n = mft_model_nx(M, ld ? ld->control : MFT_CONTROL_FORCE), i, k;
    double r[NX], rp[NX], rm[NX], x[NX], worst = 0.0;
    memcpy(x, x0, sizeof(double) * (size_t)n);
    if (mft_residual(M, ld, x, r, Ja) != MFT_OK) return HUGE_VAL;
    for (k = 0; k < n; ++k) {
        /* error-controlled finite differences: central differences at h and h/2
         * combined by Richardson extrapolation (O(h^4)), for two base steps,
         * keeping per entry the estimate whose own |D(h) - D(h/2)| is smaller.
         * One step does not fit all rows: the soft-min connector gap curves on
         * the scale eps where pair ends nearly tie (wants small h) while the
         * end-constraint row carries positions of ~30 mm (round-off wants
         * large h). */
        static const double base[2] = {3e-6, 1e-6};
        double best_err[NX];
        int b;
        for (b = 0; b < 2; ++b) {
            double h = base[b] * (1.0 + fabs(x0[k])), d1[NX], d2[NX];
            x[k] = x0[k] + h; mft_residual(M, ld, x, rp, NULL);
            x[k] = x0[k] - h; mft_residual(M, ld, x, rm, NULL);
            for (i = 0; i < n; ++i) d1[i] = (rp[i] - rm[i]) / (2 * h);
            x[k] = x0[k] + 0.5 * h; mft_residual(M, ld, x, rp, NULL);
            x[k] = x0[k] - 0.5 * h; mft_residual(M, ld, x, rm, NULL);
            x[k] = x0[k];
            for (i = 0; i < n; ++i) {
                double dd = (rp[i] - rm[i]) / h, est = fabs(dd - d1[i]);
                d2[i] = (4.0 * dd - d1[i]) / 3.0;
                if (b == 0 || est < best_err[i]) { best_err[i] = est; Jf[i * n + k] = d2[i]; Je[i * n + k] = est; }
            }
        }
    }
    for (i = 0; i < n; ++i) {
        double rowmax = 0.0;
        for (k = 0; k < n; ++k) rowmax = fmax(rowmax, fabs(Ja[i * n + k]));
        for (k = 0; k < n; ++k) {
            /* relative error after allowing 10x the FD's own error estimate
             * (round-off and truncation), so that FD noise is not called an error */
            double fl = fmax(1e-3 * rowmax, 1e-6);
            double d = fabs(Ja[i * n + k] - Jf[i * n + k]) - 10.0 * Je[i * n + k];
            double e = d > 0.0 ? d / (fl + fabs(Jf[i * n + k])) : 0.0;
            if (e > worst) { worst = e; *wi = i; *wk = k; }
        }
    }
    return worst;
}

static void test_jacobian(void)
{
    const char *pat[5][2] = {{"STS", "ssss"}, {"TST", "mmmm"}, {"SST", "smsm"}, {"TTS", "msms"}, {"SSS", "ssmm"}};
    mft_test_rng rng = {2024};
    int p, de, ctl, rep;
    double worst_all = 0.0;
    TEST_SECTION("full Jacobian vs FD of the residual");
    for (p = 0; p < 5; ++p)
        for (de = 0; de < 2; ++de)
            for (ctl = 0; ctl < 2; ++ctl)
                for (rep = 0; rep < 2; ++rep) {
                    mft_model M;
                    mft_load L;
                    double x[NX], e;
                    int n, i, wi = -1, wk = -1;
                    char buf[200];
                    tc_model(&M, 4, pat[p][0], pat[p][1], de);
                    memset(&L, 0, sizeof L);
                    L.control = ctl ? MFT_CONTROL_DISP : MFT_CONTROL_FORCE;
                    L.Fz = ctl ? 0.0 : mft_test_uniform(&rng, -1.0, 1.6);
                    L.Fs = mft_test_uniform(&rng, -0.5, 0.5);
                    L.M = mft_test_uniform(&rng, -0.5, 0.5);
                    L.uz = mft_test_uniform(&rng, -0.5, 2.0);
                    n = mft_model_nx(&M, L.control);
                    memset(x, 0, sizeof x);
                    tc_random_q(&M, &rng, x, 0.25);
                    for (i = M.nq; i < n; ++i) x[i] = mft_test_uniform(&rng, -0.3, 0.6);
                    e = jac_check(&M, &L, x, &wi, &wk);
                    worst_all = fmax(worst_all, e);
                    snprintf(buf, sizeof buf, "%s/%s contact_de=%d %s: Jacobian rel err %.2e (worst entry %d,%d)", pat[p][0],
                             pat[p][1], de, ctl ? "DISP" : "FORCE", e, wi, wk);
                    mft_test_record_(e < 1e-6, __FILE__, __LINE__, buf);
                }
    printf("   worst Jacobian rel err over all states: %.2e\n", worst_all);
}

static void test_reference_equilibrium(void)
{
    mft_model M;
    double x[NX], r[NX], qmax = 0.0;
    int n, i, de;
    mft_solve_info info;
    TEST_SECTION("q = 0 is an equilibrium of the unloaded structure");
    for (de = 0; de < 2; ++de) {
        tc_model(&M, 6, NULL, NULL, de);
        n = mft_model_nx(&M, MFT_CONTROL_FORCE);
        memset(x, 0, sizeof x);
        EXPECT_EQ_INT(mft_residual(&M, NULL, x, r, NULL), MFT_OK);
        {
            double mq = 0.0, mg = 0.0;
            for (i = 0; i < M.nq; ++i) mq = fmax(mq, fabs(r[i]));
            for (i = M.nq; i < M.nq + M.nmu; ++i) mg = fmax(mg, fabs(r[i]));
            EXPECT_NEAR(mq, 0.0, 0.0); /* q rows exactly 0 at q = 0, multipliers 0 */
            EXPECT_NEAR(mg, 0.0, 0.0); /* g_C, g_F exactly 0 */
            /* an enforced contact row is the SFB function: sqrt(eps^2) = eps at w = lambda = 0 */
            for (i = M.nq + M.nmu; i < n; ++i) {
                int k = i - M.nq - M.nmu, off = (k < 2 * M.N && k % 2 == 0 && !M.contact_de);
                EXPECT_NEAR(r[i], off ? 0.0 : M.eps, 1e-18);
            }
        }
        EXPECT_EQ_INT(mft_reference(&M, MFT_CONTROL_FORCE, x, &info), MFT_OK);
        qmax = 0.0;
        for (i = 0; i < M.nq; ++i) qmax = fmax(qmax, fabs(x[i]));
        printf("   contact_de=%d: reference solve |q|max = %.3e (eps = %.0e), %d iterations\n", de, qmax, M.eps, info.iterations);
        EXPECT_TRUE(qmax < 10.0 * M.eps); /* O(eps): the SFB smoothing opens the contacts by ~eps */
        mft_residual(&M, NULL, x, r, NULL);
        {
            double mx = 0.0;
            for (i = 0; i < n; ++i) mx = fmax(mx, fabs(r[i]));
            EXPECT_TRUE(mx < 1e-9);
        }
    }
}

static void test_energy_work(void)
{
    mft_model M;
    mft_qs_opts o;
    mft_history h;
    int s, n = 40;
    double W = 0.0, Fmax = 1.0;
    TEST_SECTION("internal energy = work of the end force along the ramp (before the snap)");
    tc_model(&M, 6, NULL, NULL, 0);
    memset(&o, 0, sizeof o);
    o.nsteps = n;
    o.load_end.Fz = Fmax; /* below the snap force f(l1) H = 1.131 N */
    EXPECT_EQ_INT(mft_history_alloc(&h, &M, MFT_CONTROL_FORCE, n + 1), MFT_OK);
    EXPECT_EQ_INT(mft_quasistatic(&M, &o, &h, NULL), MFT_OK);
    EXPECT_EQ_INT(h.count, n + 1);
    for (s = 1; s < h.count; ++s)
        W += 0.5 * (h.rec[s].load.Fz + h.rec[s - 1].load.Fz) * (h.rec[s].end.uz - h.rec[s - 1].end.uz);
    {
        const mft_record *r = &h.rec[h.count - 1];
        double U = r->e.helical + r->e.connector;
        double U0 = h.rec[0].e.helical + h.rec[0].e.connector;
        /* trapezoid error ~ dF^2/12 * |d2u/dF2| * F; the response is piecewise
         * linear in F except through the wedge's geometric nonlinearity, so a
         * 0.5% bound is generous; the contact work -lambda w is O(eps) */
        printf("   U(F=%.2f) - U(0) = %.6e N mm, trapezoid int F duz = %.6e N mm, rel diff %.2e; external energy %.6e\n", Fmax,
               U - U0, W, fabs(U - U0 - W) / fabs(W), r->e.external);
        EXPECT_REL(U - U0, W, 5e-3, 1e-6);
        EXPECT_REL(r->e.external, -Fmax * r->end.uz, 1e-12, 1e-12);
        EXPECT_REL(r->e.total, r->e.helical + r->e.connector + r->e.external, 1e-12, 1e-12);
    }
    mft_history_free(&h);
}

int main(void)
{
    printf("test_assembly (mft %s)\n", mft_version());
    test_jacobian();
    test_reference_equilibrium();
    test_energy_work();
    return mft_test_report();
}
