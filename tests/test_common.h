/* test_common.h - helpers shared by the mft.h tests (include after mft.h
 * with MFT_IMPLEMENTATION and tests/mft_test.h). */
#ifndef MFT_TEST_COMMON_H
#define MFT_TEST_COMMON_H
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define TC_MAXX (4 * MFT_MAX_MODULES + 2 * MFT_MAX_MODULES + 3 * MFT_MAX_MODULES + 1)

/* Chain reconstruction used by tc_model (MFT_CHAIN_DEFAULT = clamped). */
static int tc_chain = MFT_CHAIN_DEFAULT;
/* Connector gaps used by tc_model (MFT_CONFORM_DEFAULT = the faces that meet). */
static int tc_conform = MFT_CONFORM_DEFAULT;

/* The creeping tube (the case of tests/fuzz/fuzz_drivers.c, rounded):
 * literal kinematics, SPC, default, SPC connectors (face gaps), D/E contact
 * on, eps = 2.1e-4; exits when the model is refused. Shared by the snap
 * stall tests of test_quasistatic.c and test_relax.c. */
static inline void tc_creeping_tube(mft_model *M)
{
    mft_config c;
    char msg[160];
    memset(&c, 0, sizeof c);
    c.n_modules = 4; c.R = 2.14; c.l = 3.28; c.beta_deg = 51.2; c.eps = 2.1e-4; c.end_s = 0.04;
    c.contact_de = MFT_CONTACT_DE_ON; c.kinematics = MFT_KIN_LITERAL;
    c.connector[0] = c.connector[2] = MFT_CON_SPC; c.connector[1] = MFT_CON_DEFAULT;
    c.hand[0] = c.hand[3] = MFT_HAND_MIRRORED; c.hand[1] = c.hand[2] = MFT_HAND_STANDARD;
    if (mft_model_init(M, &c, msg, sizeof msg) != MFT_OK) { printf("model: %s\n", msg); exit(2); }
}

/* Model with N modules, connector string like "ST" (S = SPC, T = TPC) and
 * handedness string like "smz" (s standard, m mirrored in s, z mirrored in
 * z); NULL = default. The chain is tc_chain, the connector form tc_conform. */
static inline int tc_model(mft_model *M, int N, const char *con, const char *hand, int contact_de)
{
    mft_config c = mft_config_default();
    char msg[256];
    int i, st;
    c.n_modules = N;
    for (i = 0; con && con[i] && i < N - 1; ++i) c.connector[i] = con[i] == 'T' ? MFT_CON_TPC : MFT_CON_SPC;
    for (i = 0; hand && hand[i] && i < N; ++i)
        c.hand[i] = hand[i] == 'm' ? MFT_HAND_MIRRORED : hand[i] == 'z' ? MFT_HAND_MIRRORED_Z : MFT_HAND_STANDARD;
    c.chain = tc_chain;
    c.connector_form = tc_conform;
    c.contact_de = contact_de ? MFT_CONTACT_DE_ON : MFT_CONTACT_DE_OFF;
    st = mft_model_init(M, &c, msg, sizeof msg);
    if (st != MFT_OK) printf("  model init failed: %s\n", msg);
    return st;
}

/* Random coordinates: u small, angles in +-amax, gamma in [-0.1, 2.0] (all
 * phases of the Table S1 circular law). */
static inline void tc_random_q(const mft_model *M, mft_test_rng *rng, double *q, double amax)
{
    int m, j;
    for (m = 0; m < M->N; ++m) {
        q[3 * m] = mft_test_uniform(rng, -0.05, 0.05);
        q[3 * m + 1] = mft_test_uniform(rng, -amax, amax);
        q[3 * m + 2] = mft_test_uniform(rng, -amax, amax);
    }
    for (j = 0; j + 1 < M->N; ++j) q[3 * M->N + j] = mft_test_uniform(rng, -0.1, 2.0);
}

/* Relative error with a floor: |a-b| / max(|a|, |b|, floor). */
static inline double tc_relerr(double a, double b, double floor_)
{
    double s = fabs(a) > fabs(b) ? fabs(a) : fabs(b);
    if (s < floor_) s = floor_;
    if (!(s > 0.0)) return fabs(a - b) == 0.0 ? 0.0 : HUGE_VAL;
    return fabs(a - b) / s;
}

/* Worst relative error of a vector a against b (n), floor = fl * max|b| (+tiny). */
static inline double tc_vec_err_abs(const double *a, const double *b, int n, double fl, double abs_floor, int *worst);
static inline double tc_vec_err(const double *a, const double *b, int n, double fl, int *worst)
{
    return tc_vec_err_abs(a, b, n, fl, 0.0, worst);
}
/* as tc_vec_err, with the floor at least abs_floor (FD noise on zero blocks) */
static inline double tc_vec_err_abs(const double *a, const double *b, int n, double fl, double abs_floor, int *worst)
{
    double mx = 0.0, e = 0.0;
    int i;
    for (i = 0; i < n; ++i) { if (fabs(b[i]) > mx) mx = fabs(b[i]); if (fabs(a[i]) > mx) mx = fabs(a[i]); }
    if (worst) *worst = -1;
    for (i = 0; i < n; ++i) {
        double r = tc_relerr(a[i], b[i], (fl * mx > abs_floor ? fl * mx : abs_floor) + 1e-300);
        if (!(r <= e)) { e = r; if (worst) *worst = i; }
    }
    return e;
}
#endif
