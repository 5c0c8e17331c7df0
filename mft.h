/* mft.h - Mixed Folded Tubes (MFT) with the BiPlan model, in one C header.
 *
 * Version 0.1.0 (2026-12-14). Public domain / MIT, see the end of the file.
 *
 * Simulates origami-inspired mixed folded tubes: rigid elements joined by
 * bistable planar fold strips ("BiPlans"), following the supporting
 * information (SI) S1-S12 of "Beyond Crease Geometry: Multistability in
 * Origami-Inspired Structures through Local Fold Architectures". Every
 * reading of the SI that the text leaves open is listed in docs/MODEL.md.
 *
 * USAGE
 *   In exactly ONE C or C++ file:
 *       #define MFT_IMPLEMENTATION
 *       #include "mft.h"
 *   Everywhere else just #include "mft.h". Link with -lm (and -llapacke
 *   when MFT_USE_LAPACKE is defined).
 *
 * OPTIONS (define before including the implementation)
 *   MFT_STATIC          make every function static (private to one file)
 *   MFT_USE_LAPACKE     enable the LAPACKE linear-solver back ends
 *   MFT_MALLOC/MFT_FREE your allocator: MFT_MALLOC(sz,ctx), MFT_FREE(p,ctx)
 *                       (define both or neither; ctx is the user pointer)
 *
 * CONTENTS (sections follow the SI; grep for ">>name")
 *   1 >>results     error codes and messages
 *   2 >>laws        fold constitutive laws f = Psi'(w)            (S10, Table S1)
 *   3 >>strips      exact BiPlan strip integrals                   (Eqs. 13-16)
 *   4 >>model       structure description, Table S1 defaults       (Table S1)
 *   5 >>module      module kinematics, helical BiPlan, g_C, g_F    (S5.A, S6)
 *   6 >>connector   SPC / TPC circular-crease connectors           (S5.B)
 *   7 >>contact     smoothed Fischer-Burmeister contact            (S2, S7)
 *   8 >>chain       global reconstruction, end outputs             (S8)
 *   9 >>assembly    augmented residual and Jacobian
 *  10 >>linalg      dense LU, Cholesky, symmetric eigenvalues, LAPACKE
 *  11 >>newton      Newton / Gauss-Newton with pseudo-transient fallback (S4)
 *  12 >>quasistatic incremental quasi-static driver and history   (S4, Fig. S2.B)
 *  13 >>stability   constrained reduced-Hessian criterion          (S9, S11)
 *  14 >>calibration measured data, S10 calibration, residual loop  (S10)
 *
 * UNITS: mm, N, s. Angles are radians in the API; *_deg fields are degrees.
 */
#ifndef MFT_H_INCLUDED
#define MFT_H_INCLUDED

#include <stddef.h>

#define MFT_VERSION_MAJOR 0
#define MFT_VERSION_MINOR 1
#define MFT_VERSION_PATCH 0
#define MFT_VERSION_STRING "0.1.0"

#ifdef MFT_STATIC
#define MFTDEF static
#else
#define MFTDEF extern
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* ======================================================================
 * 1 >>results : error codes. MFT_OK = 0, failures are negative.
 * ==================================================================== */
#define MFT__RESULT_LIST(X) \
    X(MFT_OK,                  0, "success") \
    X(MFT_ERR_ARG,            -1, "invalid argument (NULL pointer or size out of range)") \
    X(MFT_ERR_GEOMETRY,       -2, "invalid geometry: need R>0, l>0, 0<beta<90 deg and 0 < H2 = l*tan(beta) < H (raise H or lower beta)") \
    X(MFT_ERR_NONFINITE,      -3, "a non-finite number (NaN or Inf) was given or produced") \
    X(MFT_ERR_LAW,            -4, "invalid fold law: need 1..8 segments, breakpoints > 0 and strictly increasing, finite slopes") \
    X(MFT_ERR_LAW_UNSTABLE,   -5, "fold law has no stable open phase where one is required (last slope must be > 0 with a zero of f beyond the spinodal)") \
    X(MFT_ERR_NOMEM,          -6, "out of memory (or the workspace given is too small: query its size first)") \
    X(MFT_ERR_SINGULAR,       -7, "singular linear system (the structure has an unconstrained mode)") \
    X(MFT_ERR_NOT_CONVERGED,  -8, "Newton did not converge (raise max_iter, use more load steps, or loosen tol_res)") \
    X(MFT_ERR_PARSE,          -9, "malformed input data") \
    X(MFT_ERR_UNSUPPORTED,   -10, "not available in this build (define MFT_USE_LAPACKE and link -llapacke)") \
    X(MFT_ERR_CAPACITY,      -11, "capacity exceeded (too many modules, segments or records)")

typedef enum mft_result {
#define MFT__X(name, val, msg) name = val,
    MFT__RESULT_LIST(MFT__X)
#undef MFT__X
    MFT_RESULT_MIN_ = -12
} mft_result;

/* Text for a result code (never NULL). */
MFTDEF const char *mft_result_string(int code);
/* Runtime version string, equal to MFT_VERSION_STRING. */
MFTDEF const char *mft_version(void);

/* ======================================================================
 * 2 >>laws : fold constitutive laws. Force per unit fold length f(w) [N/mm]
 * of the local elongation (opening) w [mm], f(0) = 0, piecewise linear:
 *   slope k[0] on w < brk[0], k[j] on brk[j-1] <= w < brk[j], k[nseg-1]
 *   beyond the last breakpoint; f continuous. Psi(w) = int_0^w f.
 * For w < 0 (reachable only inside the contact smoothing) slope k[0]
 * continues. Table S1: circular folds k = [0.9,-0.2,0.6] N/mm^2,
 * breakpoints [0.2,1.3] mm; helical fold linear, k = 1.3 N/mm^2.
 * ==================================================================== */
#define MFT_LAW_MAX_SEG 8

typedef struct mft_law {
    int    nseg;                    /* number of linear segments, 1..8     */
    double k[MFT_LAW_MAX_SEG];      /* slopes [N/mm^2], (nseg)             */
    double brk[MFT_LAW_MAX_SEG];    /* breakpoints [mm], (nseg-1), > 0, increasing */
    /* derived by mft_law_init: */
    double fb[MFT_LAW_MAX_SEG];     /* f at each breakpoint [N/mm]         */
    double pb[MFT_LAW_MAX_SEG];     /* Psi at each breakpoint [N]          */
} mft_law;

/* Set up a general piecewise-linear law; copies k (nseg) and brk (nseg-1). */
MFTDEF int mft_law_init(mft_law *law, int nseg, const double *k, const double *brk);
MFTDEF int mft_law_linear(mft_law *law, double k);
MFTDEF int mft_law_trilinear(mft_law *law, const double k[3], const double brk[2]);
/* Table S1 laws. */
MFTDEF void mft_law_table_s1_circ(mft_law *law);
MFTDEF void mft_law_table_s1_helic(mft_law *law);
/* Index of the segment holding w (0..nseg-1). */
MFTDEF int    mft_law_segment(const mft_law *law, double w);
MFTDEF double mft_law_force(const mft_law *law, double w);     /* f(w)     */
MFTDEF double mft_law_energy(const mft_law *law, double w);    /* Psi(w)   */
MFTDEF double mft_law_stiffness(const mft_law *law, double w); /* f'(w)    */
/* Stable phases: the w >= 0 where f = 0 and f' > 0 (w = 0 always counts when
 * k[0] > 0). Writes up to max values into w_out, returns how many exist. */
MFTDEF int mft_law_stable_phases(const mft_law *law, double *w_out, int max);
/* MFT_OK if the law has an open stable phase w* > 0 (bistable), else
 * MFT_ERR_LAW_UNSTABLE. */
MFTDEF int mft_law_check_bistable(const mft_law *law);
/* Phase of w: 0 = closed side (below the first negative-slope segment),
 * 2 = open side (beyond the last negative-slope segment), 1 = spinodal.
 * A law without a negative slope is all closed (0). */
MFTDEF int mft_law_phase(const mft_law *law, double w);

/* ======================================================================
 * 3 >>strips : a BiPlan strip of length L whose elongation varies linearly
 * from wa (x = 0) to wb (x = L). Exact (piecewise Simpson) integrals:
 *   E   = int_0^L Psi(w(x)) dx
 *   g   = [dE/dwa, dE/dwb]
 *   h   = [d2E/dwa2, d2E/dwa dwb, d2E/dwb2]
 * Any of g, h may be NULL. Robust for wa == wb and for any breakpoints.
 * ==================================================================== */
MFTDEF double mft_strip_energy(const mft_law *law, double L, double wa, double wb,
                               double g[2], double h[3]);
/* Length fractions of the strip in phase 0 (closed), 1 (spinodal), 2 (open). */
MFTDEF void mft_strip_phase_fractions(const mft_law *law, double wa, double wb, double frac[3]);

/* >>core-api-end (sections 4-13 are declared above this line) */

/* ======================================================================
 * 14 >>calibration : measured data files, S10 calibration and the
 * residual loop (issue 4). Declarations.
 *
 * Data file (plain CSV, see docs/CALIBRATION.md): lines "# key: value" set
 * up the test (structure, folds, modules, R, l, beta_deg, control, gravity,
 * noise_sd; other keys are kept and reported as ignored), a "#" line
 * without a colon is a comment, then one header line naming the columns
 * (trial, specimen, t, F, u, ur, theta; any order, any subset holding F
 * and u), then one sample per row. Rows of one trial are contiguous and t
 * increases strictly within a trial.
 *
 * Circular Folded Tube (CFT) forward model: n circular folds in series,
 * each a BiPlan of length Lc = 2 pi R with uniform opening w_i, loaded by
 * the axial force F (tension positive). Fold i (i = 0 at the clamp) obeys
 *   a Lc f(w_i - w0) + c dw_i/dt + Q_i = Fe_i,   w_i >= 0 (contact),
 *   dQ_i/dt = a Lc kv dw_i/dt - Q_i/tau                        (creep),
 *   Fe_i = play(F + s_g W (n - i), Ff)                 (gravity, friction),
 *   u = sum_i w_i + C F + d0                    (compliance, sensor offset),
 * with the law f of section 2 and a the specimen force scale. Implicit
 * Euler in time; the root of the piecewise-linear step equation is found by
 * marching from the previous opening in the direction of the force
 * imbalance, so each fold stays on its branch and snaps when the branch
 * ends. Without c and kv the model is rate independent (one solve per
 * sample).
 * ==================================================================== */
#define MFT_CAL_MAX_FOLDS   64
#define MFT_CAL_MAX_SPEC    32
#define MFT_CAL_MAX_PARAMS  48
#define MFT_CAL_MAX_IGNORED 16

typedef enum mft_cal_column {
    MFT_CAL_COL_TRIAL, MFT_CAL_COL_SPECIMEN, MFT_CAL_COL_T, MFT_CAL_COL_F,
    MFT_CAL_COL_U, MFT_CAL_COL_UR, MFT_CAL_COL_THETA, MFT_CAL_COL_COUNT
} mft_cal_column;

typedef enum mft_cal_gravity {
    MFT_CAL_GRAVITY_NONE, MFT_CAL_GRAVITY_FREE_END_DOWN, MFT_CAL_GRAVITY_FREE_END_UP,
    MFT_CAL_GRAVITY_HORIZONTAL, MFT_CAL_GRAVITY_COUNT
} mft_cal_gravity;

/* A parsed data file. Owned by the caller; free with mft_cal_data_free. */
typedef struct mft_cal_data {
    int    structure;          /* 0 = cft (default), 1 = mft               */
    int    folds, modules;     /* 0 when not declared                      */
    double R, l, beta_deg;     /* 0 when not declared                      */
    int    control;            /* 0 = force (default), 1 = displacement    */
    int    gravity;            /* mft_cal_gravity, default NONE            */
    double noise_sd;           /* declared noise SD [mm], < 0 if absent    */
    int    n;                  /* number of samples                        */
    int    has[MFT_CAL_COL_COUNT];     /* column present in the file        */
    double *col[MFT_CAL_COL_COUNT];    /* (n) each, NULL when absent        */
    int    ntrial;             /* trials (contiguous row groups)           */
    int   *trial_start;        /* (ntrial + 1) first row of each trial     */
    int   *trial_id;           /* (ntrial) trial number from the file      */
    int   *trial_spec;         /* (ntrial) index into spec_id              */
    int    nspec;
    int   *spec_id;            /* (nspec) specimen numbers from the file   */
    int    nignored;           /* ignored keys/columns (first 16 stored)   */
    char   ignored[MFT_CAL_MAX_IGNORED][48];
    int    err_line;           /* on MFT_ERR_PARSE: 1-based line, 0 = none */
    char   err_msg[160];       /* on MFT_ERR_PARSE: the reason             */
    void  *alloc_ctx;
    void  *mem_d, *mem_i;      /* private: the two allocations            */
} mft_cal_data;

/* Parse len bytes of text (need not be NUL-terminated). On MFT_ERR_PARSE,
 * d->err_line and d->err_msg say where and why; nothing stays allocated.
 * On MFT_OK free with mft_cal_data_free. */
MFTDEF int  mft_cal_parse(mft_cal_data *d, const char *text, size_t len, void *alloc_ctx);
/* Read and parse a file (MFT_ERR_ARG with err_msg set if it cannot be read). */
MFTDEF int  mft_cal_load(mft_cal_data *d, const char *path, void *alloc_ctx);
MFTDEF void mft_cal_data_free(mft_cal_data *d);

/* Candidate effects, named exactly as in the output. */
typedef enum mft_cal_effect {
    MFT_CAL_DAMPING, MFT_CAL_FRICTION, MFT_CAL_GRAVITY, MFT_CAL_REST_OFFSET,
    MFT_CAL_COMPLIANCE, MFT_CAL_CREEP, MFT_CAL_SENSOR_OFFSET, MFT_CAL_EFFECT_COUNT
} mft_cal_effect;
MFTDEF const char *mft_cal_effect_name(int effect); /* "damping", ... */

/* Effect parameters (index into mft_cft_model.effect). */
typedef enum mft_cal_param {
    MFT_CAL_P_DAMPING,       /* c   [N s/mm] viscous fold force c dw/dt      */
    MFT_CAL_P_FRICTION,      /* Ff  [N] Coulomb fold force (play half-width) */
    MFT_CAL_P_WEIGHT,        /* W   [N] weight of one ring element           */
    MFT_CAL_P_REST_OFFSET,   /* w0  [mm] stress-free fold opening            */
    MFT_CAL_P_COMPLIANCE,    /* C   [mm/N] series spring compliance          */
    MFT_CAL_P_CREEP_K,       /* kv  [N/mm^2] relaxing stiffness per length  */
    MFT_CAL_P_CREEP_TAU,     /* tau [s] relaxation time (> 0 when kv != 0)  */
    MFT_CAL_P_SENSOR_OFFSET, /* d0  [mm] constant displacement offset        */
    MFT_CAL_P_COUNT
} mft_cal_param;

typedef struct mft_cft_model {
    mft_law law;               /* fold law, force per unit fold length     */
    int     folds;             /* n, 1..MFT_CAL_MAX_FOLDS                  */
    double  R;                 /* fold length is 2 pi R [mm]               */
    double  force_scale;       /* specimen factor a (0 means 1)            */
    double  gravity_sign;      /* +1 free end down, -1 free end up, 0 none */
    double  effect[MFT_CAL_P_COUNT];
    int     substeps;          /* with damping/creep: at most 2^substeps
                                  implicit-Euler steps per sample interval,
                                  chosen by step doubling (0 -> 6)        */
} mft_cft_model;

/* Simulate one force-controlled trial: F (n) applied, zero-order hold
 * between samples, t (n) strictly increasing or NULL (rate-independent
 * only). Writes u (n); w (n x folds, row-major) may be NULL. */
MFTDEF int mft_cft_simulate(const mft_cft_model *m, int n, const double *t, const double *F,
                            double *u, double *w);

/* Generic nonlinear least squares (Levenberg-Marquardt, forward-difference
 * Jacobian). resid(user, theta, changed, r) writes the m residuals and
 * returns MFT_OK (a negative value rejects the point); changed is the only
 * index of theta moved since the last call with changed == -1 (a Jacobian
 * column), or -1. step (np) are the difference steps; a zero step holds
 * that parameter fixed (its row and column of cov_unscaled are zero and the
 * rank and condition refer to the free parameters). */
typedef int (*mft_cal_resid_fn)(void *user, const double *theta, int changed, double *r);
typedef struct mft_cal_lsq_info {
    int    iterations;         /* LM iterations used                        */
    double rss;                /* final residual sum of squares            */
    int    rank;               /* numerical rank of the column-scaled J    */
    double cond;               /* 2-norm condition of the column-scaled J  */
} mft_cal_lsq_info;
/* cov_unscaled (np x np, may be NULL) receives pinv(J^T J). */
MFTDEF int mft_cal_lsq(mft_cal_resid_fn resid, void *user, int np, int m, double *theta,
                       const double *step, int max_iter, double *cov_unscaled,
                       mft_cal_lsq_info *info, void *alloc_ctx);

/* Plug-in forward model (for MFT data, once the MFT driver exists): predict
 * u for rows first..first+count-1 of one trial from the circular fold law,
 * the specimen force scale and the effect parameters. */
typedef int (*mft_cal_forward_fn)(void *user, const mft_cal_data *d, int trial,
                                  const mft_law *law, double force_scale,
                                  const double effect[MFT_CAL_P_COUNT], double *u_out);

typedef struct mft_cal_options {
    int      max_rounds;       /* effects added at most (0 -> 3)            */
    int      screen;           /* candidates refitted per round, best signature
                                  scores first (0 -> all 7)                 */
    int      max_iter;         /* LM iterations per fit (0 -> 20)           */
    double   min_gain;         /* relative held-out RMS gain to accept (0 -> 0.05) */
    int      bootstrap;        /* S10 bootstrap resamples (0 -> 200)        */
    unsigned seed;             /* bootstrap seed (0 -> 12345)               */
    mft_cal_forward_fn forward;/* NULL -> built-in CFT model                */
    void    *forward_user;
    void    *alloc_ctx;
} mft_cal_options;
MFTDEF mft_cal_options mft_cal_options_default(void);

/* One model in the loop: the baseline or the model after an added effect. */
typedef struct mft_cal_stage {
    int    effect;             /* -1 baseline, else the effect added        */
    double rms, rms_sd;        /* held-out RMS [mm] and its spread over trials */
    double rss_train;          /* training residual sum of squares          */
    double bic;                /* information criterion with n_eff          */
    double z;                  /* added effect parameter / its SD           */
    double white_p;            /* held-out whiteness p-value (AR(1) removed) */
} mft_cal_stage;

typedef struct mft_cal_report {
    /* S10: law from the median over specimens, bootstrap covariance */
    int     s10_ok;            /* 1 if the S10 fit ran                      */
    int     s10_trilinear;     /* 1 trilinear, 0 linear (no snap seen)      */
    mft_law s10_law;
    double  s10_p[5], s10_sd[5];   /* k1,k2,k3 [N/mm^2], l1,l2 [mm]         */
    double  s10_cov[25];       /* (5 x 5) covariance of s10_p               */
    int     s10_rank;          /* rank of s10_cov                           */
    double  s10_cond;          /* condition of the open-branch LSQ design   */
    double  s10_f1, s10_f2;    /* instability forces per length [N/mm]      */
    int     s10_f2_bound;      /* 1: contraction instability never reached,
                                  s10_f2 is only an upper bound            */
    int     s10_units;         /* specimens (or trials) the median runs over */
    /* loop */
    int     ntrain, ntest;     /* samples used for fitting / held out       */
    int     holdout_specimens; /* 1 whole specimens held out, 0 trials      */
    double  noise_floor;       /* estimated noise SD [mm]                   */
    double  noise_rho;         /* its lag-1 correlation                     */
    double  noise_declared;    /* from the file, < 0 if absent              */
    double  n_eff_ratio;       /* effective / actual sample size            */
    int     nstage;
    mft_cal_stage stage[MFT_CAL_EFFECT_COUNT + 1];
    int     n_added;
    int     effects_added[MFT_CAL_EFFECT_COUNT];
    double  rms_before, rms_after, rms_before_sd, rms_after_sd;
    double  score[MFT_CAL_EFFECT_COUNT];     /* first-round signature score (0..1) */
    double  tried_rms[MFT_CAL_EFFECT_COUNT]; /* first-round held-out RMS if refitted, else -1 */
    int     applicable[MFT_CAL_EFFECT_COUNT];
    int     unexplained;       /* 1 if structure remains that nothing explains */
    char    verdict[400];
    char    indistinct[400];   /* "" or which effects cannot be told apart and how to separate them */
    /* final parameters */
    int     np;
    char    pname[MFT_CAL_MAX_PARAMS][24];
    double  pval[MFT_CAL_MAX_PARAMS], psd[MFT_CAL_MAX_PARAMS];
    int     rank;              /* of the final LM Jacobian                  */
    double  cond;
    mft_law law;               /* final law (population: mean specimen)     */
    double  effect[MFT_CAL_P_COUNT];   /* final effect parameters            */
    /* private: models for mft_cal_predict */
    int     nlaw_, np_before_, np_after_, use_before_[MFT_CAL_P_COUNT], use_after_[MFT_CAL_P_COUNT];
    double  theta_before_[MFT_CAL_MAX_PARAMS], theta_after_[MFT_CAL_MAX_PARAMS];
    char    message[160];      /* reason when mft_cal_run fails             */
} mft_cal_report;

/* S10 calibration and the residual loop on a CFT data set. */
MFTDEF int mft_cal_run(const mft_cal_data *d, const mft_cal_options *opt, mft_cal_report *rep);
/* Model prediction of every sample (u, n) with the baseline (which = 0) or
 * the final model (which = 1); is_heldout (n, may be NULL) flags held-out rows. */
MFTDEF int mft_cal_predict(const mft_cal_data *d, const mft_cal_report *rep,
                           const mft_cal_options *opt, int which, double *u, int *is_heldout);
/* Text / JSON report into buf (cap bytes, NUL-terminated, may be NULL with
 * cap 0): returns the length needed, excluding the NUL. */
MFTDEF size_t mft_cal_report_text(const mft_cal_report *rep, const mft_cal_data *d, char *buf, size_t cap);
MFTDEF size_t mft_cal_report_json(const mft_cal_report *rep, char *buf, size_t cap);
/* >>calibration-api-end */

#ifdef __cplusplus
}
#endif
#endif /* MFT_H_INCLUDED */

/* ====================================================================== */
/* ========================== IMPLEMENTATION ============================ */
/* ====================================================================== */
#ifdef MFT_IMPLEMENTATION
#ifndef MFT__IMPLEMENTATION_DONE
#define MFT__IMPLEMENTATION_DONE

#include <math.h>
#include <string.h>

#if defined(MFT_MALLOC) != defined(MFT_FREE)
#error "mft.h: define both MFT_MALLOC and MFT_FREE, or neither"
#endif
#ifndef MFT_MALLOC
#include <stdlib.h>
#define MFT_MALLOC(sz, ctx) ((void)(ctx), malloc(sz))
#define MFT_FREE(p, ctx) ((void)(ctx), free(p))
#endif

#ifdef MFT_STATIC
#define MFT__DEF static
#else
#define MFT__DEF
#endif

#define MFT__PI 3.14159265358979323846

static int mft__finite(double v) { return v == v && v - v == 0.0; }

/* >>results */
MFT__DEF const char *mft_result_string(int code)
{
    switch (code) {
#define MFT__X(name, val, msg) case val: return #name ": " msg;
        MFT__RESULT_LIST(MFT__X)
#undef MFT__X
    default: return "unknown mft result code";
    }
}
MFT__DEF const char *mft_version(void) { return MFT_VERSION_STRING; }

/* >>laws */
MFT__DEF int mft_law_init(mft_law *law, int nseg, const double *k, const double *brk)
{
    int j;
    if (!law || !k || nseg < 1 || nseg > MFT_LAW_MAX_SEG) return MFT_ERR_LAW;
    if (nseg > 1 && !brk) return MFT_ERR_LAW;
    memset(law, 0, sizeof *law);
    law->nseg = nseg;
    for (j = 0; j < nseg; ++j) {
        if (!mft__finite(k[j])) return MFT_ERR_LAW;
        law->k[j] = k[j];
    }
    for (j = 0; j + 1 < nseg; ++j) {
        if (!mft__finite(brk[j]) || brk[j] <= 0.0) return MFT_ERR_LAW;
        if (j > 0 && brk[j] <= brk[j - 1]) return MFT_ERR_LAW;
        law->brk[j] = brk[j];
    }
    /* f and Psi at the breakpoints, integrating segment by segment from 0 */
    {
        double f = 0.0, p = 0.0, w = 0.0;
        for (j = 0; j + 1 < nseg; ++j) {
            double d = law->brk[j] - w;
            p += f * d + 0.5 * law->k[j] * d * d;
            f += law->k[j] * d;
            w = law->brk[j];
            law->fb[j] = f;
            law->pb[j] = p;
        }
    }
    return MFT_OK;
}

MFT__DEF int mft_law_linear(mft_law *law, double k) { return mft_law_init(law, 1, &k, NULL); }

MFT__DEF int mft_law_trilinear(mft_law *law, const double k[3], const double brk[2])
{
    return mft_law_init(law, 3, k, brk);
}

MFT__DEF void mft_law_table_s1_circ(mft_law *law)
{
    static const double k[3] = {0.9, -0.2, 0.6}, b[2] = {0.2, 1.3};
    (void)mft_law_init(law, 3, k, b);
}

MFT__DEF void mft_law_table_s1_helic(mft_law *law) { (void)mft_law_linear(law, 1.3); }

MFT__DEF int mft_law_segment(const mft_law *law, double w)
{
    int j = 0;
    while (j + 1 < law->nseg && w >= law->brk[j]) ++j;
    return j;
}

MFT__DEF double mft_law_force(const mft_law *law, double w)
{
    int j = mft_law_segment(law, w);
    if (j == 0) return law->k[0] * w;
    return law->fb[j - 1] + law->k[j] * (w - law->brk[j - 1]);
}

MFT__DEF double mft_law_energy(const mft_law *law, double w)
{
    int j = mft_law_segment(law, w);
    double d;
    if (j == 0) return 0.5 * law->k[0] * w * w;
    d = w - law->brk[j - 1];
    return law->pb[j - 1] + law->fb[j - 1] * d + 0.5 * law->k[j] * d * d;
}

MFT__DEF double mft_law_stiffness(const mft_law *law, double w)
{
    return law->k[mft_law_segment(law, w)];
}

MFT__DEF int mft_law_stable_phases(const mft_law *law, double *w_out, int max)
{
    int j, n = 0;
    for (j = 0; j < law->nseg; ++j) {
        double w0 = j == 0 ? 0.0 : law->brk[j - 1];
        double f0 = j == 0 ? 0.0 : law->fb[j - 1];
        double w1 = j + 1 < law->nseg ? law->brk[j] : HUGE_VAL;
        double ws;
        if (law->k[j] <= 0.0) continue;
        if (j == 0) ws = 0.0;
        else ws = w0 - f0 / law->k[j];
        if (ws < w0 || ws >= w1) continue;
        if (n < max && w_out) w_out[n] = ws;
        ++n;
    }
    return n;
}

MFT__DEF int mft_law_check_bistable(const mft_law *law)
{
    double w[MFT_LAW_MAX_SEG];
    int n = mft_law_stable_phases(law, w, MFT_LAW_MAX_SEG), i;
    for (i = 0; i < n; ++i)
        if (w[i] > 0.0) return MFT_OK;
    return MFT_ERR_LAW_UNSTABLE;
}

/* Spinodal interval [lo, hi): from the first to past the last negative slope. */
static int mft__law_spinodal(const mft_law *law, double *lo, double *hi)
{
    int j, first = -1, last = -1;
    for (j = 0; j < law->nseg; ++j)
        if (law->k[j] < 0.0) { if (first < 0) first = j; last = j; }
    if (first < 0 || first == 0 || last == law->nseg - 1) return 0;
    *lo = law->brk[first - 1];
    *hi = law->brk[last];
    return 1;
}

MFT__DEF int mft_law_phase(const mft_law *law, double w)
{
    double lo, hi;
    if (!mft__law_spinodal(law, &lo, &hi)) return 0;
    return w < lo ? 0 : (w < hi ? 1 : 2);
}

/* >>strips
 * On a sub-interval t in [t0,t1] of the strip parameter (x = L t) where w(t)
 * stays in one segment, Psi(w(t)) is quadratic in t, f(w(t)) t is quadratic,
 * f'(w) t^2 is quadratic: Simpson's rule is exact. Sub-intervals are cut at
 * the breakpoint crossings t_b = (b - wa)/(wb - wa), computed only for a
 * breakpoint strictly between wa and wb (so the division is safe). */
static void mft__strip_piece(const mft_law *law, double wa, double wb, double t0, double t1,
                             double acc[6])
{
    double tm = 0.5 * (t0 + t1), dt = t1 - t0, ts[3], wts[3] = {1.0, 4.0, 1.0};
    int i, seg;
    double km;
    ts[0] = t0; ts[1] = tm; ts[2] = t1;
    seg = mft_law_segment(law, wa + tm * (wb - wa));
    km = law->k[seg];
    for (i = 0; i < 3; ++i) {
        double t = ts[i], w = wa + t * (wb - wa), s = 1.0 - t, p, f, c = wts[i] * dt / 6.0;
        /* evaluate on the segment of the midpoint (exact polynomial extension) */
        if (seg == 0) { p = 0.5 * law->k[0] * w * w; f = law->k[0] * w; }
        else {
            double d = w - law->brk[seg - 1];
            p = law->pb[seg - 1] + law->fb[seg - 1] * d + 0.5 * km * d * d;
            f = law->fb[seg - 1] + km * d;
        }
        acc[0] += c * p;
        acc[1] += c * f * s;
        acc[2] += c * f * t;
        acc[3] += c * km * s * s;
        acc[4] += c * km * s * t;
        acc[5] += c * km * t * t;
    }
}

MFT__DEF double mft_strip_energy(const mft_law *law, double L, double wa, double wb,
                                 double g[2], double h[3])
{
    double acc[6] = {0, 0, 0, 0, 0, 0}, cuts[MFT_LAW_MAX_SEG + 2], lo = wa < wb ? wa : wb,
           hi = wa < wb ? wb : wa;
    int nc = 0, j;
    cuts[nc++] = 0.0;
    for (j = 0; j + 1 < law->nseg; ++j) {
        double b = law->brk[wa < wb ? j : law->nseg - 2 - j];
        if (b > lo && b < hi) {
            double t = (b - wa) / (wb - wa);
            if (t > cuts[nc - 1] && t < 1.0) cuts[nc++] = t;
        }
    }
    cuts[nc++] = 1.0;
    for (j = 0; j + 1 < nc; ++j) mft__strip_piece(law, wa, wb, cuts[j], cuts[j + 1], acc);
    if (g) { g[0] = L * acc[1]; g[1] = L * acc[2]; }
    if (h) { h[0] = L * acc[3]; h[1] = L * acc[4]; h[2] = L * acc[5]; }
    return L * acc[0];
}

MFT__DEF void mft_strip_phase_fractions(const mft_law *law, double wa, double wb, double frac[3])
{
    double lo, hi, w0 = wa < wb ? wa : wb, w1 = wa < wb ? wb : wa, span = w1 - w0;
    frac[0] = frac[1] = frac[2] = 0.0;
    if (!mft__law_spinodal(law, &lo, &hi)) { frac[0] = 1.0; return; }
    if (span <= 0.0) { frac[mft_law_phase(law, w0)] = 1.0; return; }
    {
        double a = (lo < w0 ? w0 : (lo > w1 ? w1 : lo)), b = (hi < w0 ? w0 : (hi > w1 ? w1 : hi));
        frac[0] = (a - w0) / span;
        frac[1] = (b - a) / span;
        frac[2] = (w1 - b) / span;
    }
}

/* >>core-impl-end (sections 4-13 are implemented above this line) */

/* >>calibration-impl (issue 4) */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

static const char *const mft__cal_effect_names[MFT_CAL_EFFECT_COUNT] = {
    "damping", "friction", "gravity", "rest_offset", "compliance", "creep", "sensor_offset"};

MFT__DEF const char *mft_cal_effect_name(int effect)
{
    return (effect >= 0 && effect < MFT_CAL_EFFECT_COUNT) ? mft__cal_effect_names[effect]
                                                          : "baseline";
}

/* ---- >>calibration-parser ---------------------------------------------- */
static void mft__cal_copy_clean(char *dst, size_t cap, const char *s, const char *e)
{
    size_t n = 0;
    while (s < e && n + 1 < cap) {
        unsigned char ch = (unsigned char)*s++;
        dst[n++] = (ch >= 32 && ch < 127) ? (char)ch : '?';
    }
    dst[n] = '\0';
}

static int mft__cal_fail(mft_cal_data *d, int line, const char *msg, const char *detail)
{
    d->err_line = line;
    snprintf(d->err_msg, sizeof d->err_msg, "%s%s%s", msg, detail ? ": " : "",
             detail ? detail : "");
    return MFT_ERR_PARSE;
}

static int mft__cal_space(char ch) { return ch == ' ' || ch == '\t' || ch == '\r' || ch == '\v' || ch == '\f'; }

static void mft__cal_trim(const char **s, const char **e)
{
    while (*s < *e && mft__cal_space(**s)) ++*s;
    while (*e > *s && mft__cal_space((*e)[-1])) --*e;
}

/* a finite number filling [s, e) exactly */
static int mft__cal_num(const char *s, const char *e, double *v)
{
    char buf[64], *end;
    size_t n;
    mft__cal_trim(&s, &e);
    n = (size_t)(e - s);
    if (n == 0 || n >= sizeof buf) return 0;
    memcpy(buf, s, n);
    buf[n] = '\0';
    *v = strtod(buf, &end);
    if (end == buf || *end != '\0') return 0;
    return mft__finite(*v);
}

static int mft__cal_eq(const char *s, const char *e, const char *word)
{
    size_t n = strlen(word);
    return (size_t)(e - s) == n && memcmp(s, word, n) == 0;
}

static int mft__cal_key(mft_cal_data *d, int line, const char *p, const char *q, unsigned *seen)
{
    static const char *const keys[9] = {"structure", "folds", "modules", "R", "l",
                                        "beta_deg", "control", "gravity", "noise_sd"};
    static const char *const grav[MFT_CAL_GRAVITY_COUNT] = {"none", "free_end_down",
                                                           "free_end_up", "horizontal"};
    const char *colon = p, *ks, *ke, *vs, *ve;
    char det[64];
    int idx = -1, i;
    double x = 0.0;
    while (colon < q && *colon != ':') ++colon;
    if (colon == q) return MFT_OK; /* a plain comment */
    ks = p; ke = colon; vs = colon + 1; ve = q;
    mft__cal_trim(&ks, &ke);
    mft__cal_trim(&vs, &ve);
    if (ks == ke) return MFT_OK;
    for (i = 0; i < 9; ++i)
        if (mft__cal_eq(ks, ke, keys[i])) idx = i;
    if (idx < 0) {
        if (d->nignored < MFT_CAL_MAX_IGNORED)
            mft__cal_copy_clean(d->ignored[d->nignored], sizeof d->ignored[0], ks, ve);
        d->nignored++;
        return MFT_OK;
    }
    mft__cal_copy_clean(det, sizeof det, ks, ke);
    if (*seen & (1u << idx)) return mft__cal_fail(d, line, "duplicate key", det);
    *seen |= 1u << idx;
    switch (idx) {
    case 0:
        if (mft__cal_eq(vs, ve, "cft")) d->structure = 0;
        else if (mft__cal_eq(vs, ve, "mft")) d->structure = 1;
        else return mft__cal_fail(d, line, "structure must be cft or mft", NULL);
        break;
    case 1: case 2:
        if (!mft__cal_num(vs, ve, &x) || x != floor(x) || x < 1 || x > MFT_CAL_MAX_FOLDS)
            return mft__cal_fail(d, line, "must be an integer in 1..64", det);
        if (idx == 1) d->folds = (int)x; else d->modules = (int)x;
        break;
    case 3: case 4:
        if (!mft__cal_num(vs, ve, &x) || !(x > 0.0))
            return mft__cal_fail(d, line, "must be a positive number in mm (no unit text)", det);
        if (idx == 3) d->R = x; else d->l = x;
        break;
    case 5:
        if (!mft__cal_num(vs, ve, &x) || !(x > 0.0 && x < 90.0))
            return mft__cal_fail(d, line, "beta_deg must be a number in (0, 90)", NULL);
        d->beta_deg = x;
        break;
    case 6:
        if (mft__cal_eq(vs, ve, "force")) d->control = 0;
        else if (mft__cal_eq(vs, ve, "displacement")) d->control = 1;
        else return mft__cal_fail(d, line, "control must be force or displacement", NULL);
        break;
    case 7:
        for (i = 0; i < MFT_CAL_GRAVITY_COUNT; ++i)
            if (mft__cal_eq(vs, ve, grav[i])) break;
        if (i == MFT_CAL_GRAVITY_COUNT)
            return mft__cal_fail(d, line,
                                 "gravity must be none, free_end_down, free_end_up or horizontal",
                                 NULL);
        d->gravity = i;
        break;
    default:
        if (!mft__cal_num(vs, ve, &x) || x < 0.0)
            return mft__cal_fail(d, line, "noise_sd must be a number >= 0 (mm)", NULL);
        d->noise_sd = x;
        break;
    }
    return MFT_OK;
}

MFT__DEF void mft_cal_data_free(mft_cal_data *d)
{
    if (!d) return;
    if (d->mem_d) MFT_FREE(d->mem_d, d->alloc_ctx);
    if (d->mem_i) MFT_FREE(d->mem_i, d->alloc_ctx);
    d->mem_d = d->mem_i = NULL;
    d->n = d->ntrial = d->nspec = 0;
    memset(d->col, 0, sizeof d->col);
    d->trial_start = d->trial_id = d->trial_spec = d->spec_id = NULL;
}

MFT__DEF int mft_cal_parse(mft_cal_data *d, const char *text, size_t len, void *alloc_ctx)
{
    static const char *const names[MFT_CAL_COL_COUNT] = {"trial", "specimen", "t", "F",
                                                        "u", "ur", "theta"};
    size_t nl = 1, i, pos = 0;
    int line = 0, header = 0, ncols = 0, colmap[32], c, rc = MFT_OK, cur_trial = 0,
        cur_spec = 0;
    unsigned seen = 0;
    double last_t = 0.0, *dm;
    int *im;
    char det[80];
    if (!d) return MFT_ERR_ARG;
    memset(d, 0, sizeof *d);
    d->alloc_ctx = alloc_ctx;
    d->noise_sd = -1.0;
    if (!text && len) return MFT_ERR_ARG;
    for (i = 0; i < len; ++i)
        if (text[i] == '\n') ++nl;
    if (nl > 100000000u) return mft__cal_fail(d, 0, "file too large (more than 1e8 lines)", NULL);
    dm = (double *)MFT_MALLOC(sizeof(double) * MFT_CAL_COL_COUNT * nl, alloc_ctx);
    im = (int *)MFT_MALLOC(sizeof(int) * (4 * nl + 1), alloc_ctx);
    if (!dm || !im) {
        if (dm) MFT_FREE(dm, alloc_ctx);
        if (im) MFT_FREE(im, alloc_ctx);
        return MFT_ERR_NOMEM;
    }
    d->mem_d = dm;
    d->mem_i = im;
    for (c = 0; c < MFT_CAL_COL_COUNT; ++c) d->col[c] = dm + (size_t)c * nl;
    d->trial_start = im;
    d->trial_id = im + nl + 1;
    d->trial_spec = im + 2 * nl + 1;
    d->spec_id = im + 3 * nl + 1;
    if (len >= 3 && (unsigned char)text[0] == 0xEF && (unsigned char)text[1] == 0xBB &&
        (unsigned char)text[2] == 0xBF)
        pos = 3;
    while (pos <= len && rc == MFT_OK) {
        size_t s = pos, e = pos;
        const char *p, *q;
        while (e < len && text[e] != '\n') ++e;
        pos = e + 1;
        ++line;
        for (i = s; i < e; ++i)
            if (text[i] == '\0') { rc = mft__cal_fail(d, line, "NUL byte in line", NULL); break; }
        if (rc) break;
        p = text + s;
        q = text + e;
        mft__cal_trim(&p, &q);
        if (p == q) continue;
        if (*p == '#') { rc = mft__cal_key(d, line, p + 1, q, &seen); continue; }
        if (!header) {
            const char *f = p;
            header = 1;
            for (;;) {
                const char *fe = f, *a, *b;
                int k = -1;
                while (fe < q && *fe != ',') ++fe;
                a = f; b = fe;
                mft__cal_trim(&a, &b);
                if (ncols >= 32) { rc = mft__cal_fail(d, line, "more than 32 columns", NULL); break; }
                if (a == b) { rc = mft__cal_fail(d, line, "empty column name in header", NULL); break; }
                for (c = 0; c < MFT_CAL_COL_COUNT; ++c)
                    if (mft__cal_eq(a, b, names[c])) k = c;
                if (k >= 0 && d->has[k]) {
                    rc = mft__cal_fail(d, line, "duplicate column", names[k]);
                    break;
                }
                if (k >= 0) d->has[k] = 1;
                else {
                    if (d->nignored < MFT_CAL_MAX_IGNORED) {
                        memcpy(d->ignored[d->nignored], "column ", 7);
                        mft__cal_copy_clean(d->ignored[d->nignored] + 7, sizeof d->ignored[0] - 7, a, b);
                    }
                    d->nignored++;
                }
                colmap[ncols++] = k;
                if (fe >= q) break;
                f = fe + 1;
            }
            if (!rc && (!d->has[MFT_CAL_COL_F] || !d->has[MFT_CAL_COL_U]))
                rc = mft__cal_fail(d, line, "header must name the columns F and u (e.g. trial,specimen,t,F,u)", NULL);
            continue;
        }
        {
            double v[MFT_CAL_COL_COUNT];
            int nf = 0, tr, sp;
            const char *f = p;
            for (c = 0; c < MFT_CAL_COL_COUNT; ++c) v[c] = 0.0;
            for (;;) {
                const char *fe = f;
                while (fe < q && *fe != ',') ++fe;
                if (nf >= ncols) {
                    snprintf(det, sizeof det, "expected %d", ncols);
                    rc = mft__cal_fail(d, line, "too many fields", det);
                    break;
                }
                if (colmap[nf] >= 0 && !mft__cal_num(f, fe, &v[colmap[nf]])) {
                    snprintf(det, sizeof det, "column %s", names[colmap[nf]]);
                    rc = mft__cal_fail(d, line, "field is not a finite number", det);
                    break;
                }
                ++nf;
                if (fe >= q) break;
                f = fe + 1;
            }
            if (rc) break;
            if (nf != ncols) {
                snprintf(det, sizeof det, "found %d, expected %d", nf, ncols);
                rc = mft__cal_fail(d, line, "too few fields", det);
                break;
            }
            for (c = 0; c < 2; ++c)
                if (v[c] != floor(v[c]) || fabs(v[c]) > 1e9) {
                    rc = mft__cal_fail(d, line, "must be an integer", names[c]);
                    break;
                }
            if (rc) break;
            tr = (int)v[MFT_CAL_COL_TRIAL];
            sp = (int)v[MFT_CAL_COL_SPECIMEN];
            if (d->n == 0 || tr != cur_trial) {
                int k, si = -1;
                for (k = 0; k < d->ntrial; ++k)
                    if (d->trial_id[k] == tr) break;
                if (k < d->ntrial) {
                    snprintf(det, sizeof det, "trial %d", tr);
                    rc = mft__cal_fail(d, line, "rows of a trial must be contiguous", det);
                    break;
                }
                for (k = 0; k < d->nspec; ++k)
                    if (d->spec_id[k] == sp) si = k;
                if (si < 0) { si = d->nspec; d->spec_id[d->nspec++] = sp; }
                d->trial_id[d->ntrial] = tr;
                d->trial_spec[d->ntrial] = si;
                d->trial_start[d->ntrial] = d->n;
                d->ntrial++;
                cur_trial = tr;
                cur_spec = sp;
            } else {
                if (sp != cur_spec) {
                    rc = mft__cal_fail(d, line, "specimen changes within a trial", NULL);
                    break;
                }
                if (d->has[MFT_CAL_COL_T] && !(v[MFT_CAL_COL_T] > last_t)) {
                    rc = mft__cal_fail(d, line, "t must increase strictly within a trial", NULL);
                    break;
                }
            }
            last_t = v[MFT_CAL_COL_T];
            for (c = 0; c < MFT_CAL_COL_COUNT; ++c) d->col[c][d->n] = v[c];
            d->n++;
        }
    }
    if (!rc && !header) rc = mft__cal_fail(d, line, "no header line (e.g. trial,specimen,t,F,u)", NULL);
    if (!rc && d->n == 0) rc = mft__cal_fail(d, line, "no data rows", NULL);
    if (rc) {
        int el = d->err_line;
        char msg[sizeof d->err_msg];
        memcpy(msg, d->err_msg, sizeof msg);
        mft_cal_data_free(d);
        memset(d, 0, sizeof *d);
        d->err_line = el;
        memcpy(d->err_msg, msg, sizeof msg);
        d->noise_sd = -1.0;
        return rc;
    }
    d->trial_start[d->ntrial] = d->n;
    for (c = 0; c < MFT_CAL_COL_COUNT; ++c)
        if (!d->has[c] && c != MFT_CAL_COL_TRIAL && c != MFT_CAL_COL_SPECIMEN) d->col[c] = NULL;
    return MFT_OK;
}

MFT__DEF int mft_cal_load(mft_cal_data *d, const char *path, void *alloc_ctx)
{
    FILE *fp;
    long sz;
    char *buf;
    size_t got;
    int rc;
    if (!d || !path) return MFT_ERR_ARG;
    memset(d, 0, sizeof *d);
    d->noise_sd = -1.0;
    fp = fopen(path, "rb");
    if (!fp) { snprintf(d->err_msg, sizeof d->err_msg, "cannot open %s", path); return MFT_ERR_ARG; }
    if (fseek(fp, 0, SEEK_END) != 0 || (sz = ftell(fp)) < 0 || fseek(fp, 0, SEEK_SET) != 0) {
        fclose(fp);
        snprintf(d->err_msg, sizeof d->err_msg, "cannot read %s", path);
        return MFT_ERR_ARG;
    }
    buf = (char *)MFT_MALLOC((size_t)sz + 1, alloc_ctx);
    if (!buf) { fclose(fp); return MFT_ERR_NOMEM; }
    got = fread(buf, 1, (size_t)sz, fp);
    fclose(fp);
    rc = mft_cal_parse(d, buf, got, alloc_ctx);
    MFT_FREE(buf, alloc_ctx);
    return rc;
}

/* ---- >>calibration-cft : the Circular Folded Tube forward model --------- */
/* Root of h(w) = S f(w - w0) + A (w - wn) - rhs, w >= 0, found by marching
 * from wn in the direction of -h(wn) segment by segment: the first root met
 * is the equilibrium on the current branch, or, when the branch ends, on the
 * next one (a snap). Contact clamps at w = 0. *ok = 0 if no root exists. */
static double mft__cft_fold_solve(const mft_law *law, double S, double w0, double A,
                                  double wn, double rhs, int *ok)
{
    double x = wn, hx = S * mft_law_force(law, wn - w0) - rhs;
    int j, nseg = law->nseg;
    if (hx == 0.0) return x;
    if (hx < 0.0) {
        j = mft_law_segment(law, x - w0);
        for (;;) {
            double s = S * law->k[j] + A;
            double xe = j + 1 < nseg ? w0 + law->brk[j] : HUGE_VAL;
            if (s > 0.0) {
                double xr = x - hx / s;
                if (xr < xe) return xr;
            }
            if (j + 1 >= nseg) { *ok = 0; return x; }
            hx += s * (xe - x);
            x = xe;
            ++j;
            if (hx >= 0.0) return x;
        }
    }
    j = mft_law_segment(law, x - w0);
    if (j > 0 && x - w0 <= law->brk[j - 1]) --j;
    for (;;) {
        double s = S * law->k[j] + A;
        double xl = j > 0 ? w0 + law->brk[j - 1] : -HUGE_VAL;
        if (s > 0.0) {
            double xr = x - hx / s;
            if (xr > xl) return xr > 0.0 ? xr : 0.0;
        }
        if (xl <= 0.0) return 0.0; /* contact */
        hx -= s * (x - xl);
        x = xl;
        --j;
        if (hx <= 0.0) return x;
    }
}

typedef struct mft__cft_env {
    const mft_law *law;
    double S, c, Ff, w0, kv, tau;
    int ok;
} mft__cft_env;

/* one implicit-Euler step of length dt under the fold load Fi */
static void mft__cft_step(mft__cft_env *E, const double in[3], double dt, double Fi, double out[3])
{
    double fe = in[2], wn = in[0], qn = in[1];
    double rel = E->kv > 0.0 ? 1.0 / (1.0 + dt / E->tau) : 0.0, A = E->c / dt + E->S * E->kv * rel, w;
    if (E->Ff > 0.0) {
        if (fe < Fi - E->Ff) fe = Fi - E->Ff;
        if (fe > Fi + E->Ff) fe = Fi + E->Ff;
    } else fe = Fi;
    w = mft__cft_fold_solve(E->law, E->S, E->w0, A, wn, fe - qn * rel, &E->ok);
    out[0] = w;
    out[1] = (qn + E->S * E->kv * (w - wn)) * rel;
    out[2] = fe;
}

/* step doubling: accept the two half steps when they agree with the full
 * step to tol, else split (at most 2^depth substeps per sample) */
static void mft__cft_adapt(mft__cft_env *E, double st[3], double dt, double Fi, int depth, double tol,
                           const double *full_in)
{
    double full[3], half[3], two[3];
    if (full_in) { full[0] = full_in[0]; full[1] = full_in[1]; full[2] = full_in[2]; }
    else mft__cft_step(E, st, dt, Fi, full);
    if (fabs(full[0] - st[0]) <= 1e-3 * tol && fabs(full[1] - st[1]) <= 1e-3 * tol * E->S * E->kv) {
        st[0] = full[0]; st[1] = full[1]; st[2] = full[2]; /* at rest */
        return;
    }
    mft__cft_step(E, st, 0.5 * dt, Fi, half);
    mft__cft_step(E, half, 0.5 * dt, Fi, two);
    if (depth <= 0 || fabs(full[0] - two[0]) <= tol) {
        st[0] = two[0]; st[1] = two[1]; st[2] = two[2];
        return;
    }
    mft__cft_adapt(E, st, 0.5 * dt, Fi, depth - 1, tol, half); /* its full step is `half` */
    mft__cft_adapt(E, st, 0.5 * dt, Fi, depth - 1, tol, NULL);
}

MFT__DEF int mft_cft_simulate(const mft_cft_model *m, int n, const double *t, const double *F,
                              double *u, double *w_out)
{
    double st[MFT_CAL_MAX_FOLDS][3], W, C, d0;
    mft__cft_env E;
    int nf, i, j, rate, depth;
    if (!m || !F || !u || n < 0) return MFT_ERR_ARG;
    nf = m->folds;
    if (nf < 1 || nf > MFT_CAL_MAX_FOLDS || !(m->R > 0.0) || m->law.nseg < 1) return MFT_ERR_ARG;
    E.law = &m->law;
    E.S = 2.0 * MFT__PI * m->R * (m->force_scale > 0.0 ? m->force_scale : 1.0);
    E.c = m->effect[MFT_CAL_P_DAMPING];
    E.Ff = m->effect[MFT_CAL_P_FRICTION];
    E.w0 = m->effect[MFT_CAL_P_REST_OFFSET];
    E.kv = m->effect[MFT_CAL_P_CREEP_K];
    E.tau = m->effect[MFT_CAL_P_CREEP_TAU];
    E.ok = 1;
    W = m->effect[MFT_CAL_P_WEIGHT] * m->gravity_sign;
    C = m->effect[MFT_CAL_P_COMPLIANCE];
    d0 = m->effect[MFT_CAL_P_SENSOR_OFFSET];
    if (E.c < 0.0 || E.Ff < 0.0 || E.kv < 0.0 || (E.kv > 0.0 && !(E.tau > 0.0))) return MFT_ERR_ARG;
    rate = t && (E.c > 0.0 || E.kv > 0.0);
    depth = m->substeps > 0 ? m->substeps : 6;
    for (i = 0; i < n; ++i) {
        double sumw = 0.0;
        if (i > 0 && rate && !(t[i] > t[i - 1])) return MFT_ERR_ARG;
        for (j = 0; j < nf; ++j) {
            double Fi = F[i] + W * (double)(nf - j);
            if (i == 0) {
                /* at rest before the first sample, quasi-static to F[0] */
                double z[3] = {0.0, 0.0, 0.0};
                mft__cft_env Q = E;
                Q.c = 0.0;
                Q.kv = 0.0;
                mft__cft_step(&Q, z, 1.0, Fi, st[j]);
                E.ok &= Q.ok;
            } else if (rate) {
                mft__cft_adapt(&E, st[j], t[i] - t[i - 1], Fi, depth, 2e-4, NULL);
            } else if (F[i] != F[i - 1]) { /* rate independent: same F, same state */
                double o[3];
                mft__cft_step(&E, st[j], 1.0, Fi, o);
                st[j][0] = o[0]; st[j][1] = o[1]; st[j][2] = o[2];
            }
            sumw += st[j][0];
        }
        if (!E.ok) return MFT_ERR_LAW_UNSTABLE;
        u[i] = sumw + C * F[i] + d0;
        if (w_out) for (j = 0; j < nf; ++j) w_out[(size_t)i * nf + j] = st[j][0];
    }
    return MFT_OK;
}

/* ---- >>calibration-linalg : small dense helpers ------------------------ */
/* Cyclic Jacobi: a (n x n symmetric, destroyed) -> eigenvalues ev, vectors V (columns). */
static void mft__cal_jacobi(double *a, int n, double *ev, double *V)
{
    int i, j, k, sweep;
    for (i = 0; i < n; ++i)
        for (j = 0; j < n; ++j) V[i * n + j] = i == j ? 1.0 : 0.0;
    for (sweep = 0; sweep < 60; ++sweep) {
        double off = 0.0, tot = 0.0;
        for (i = 0; i < n; ++i)
            for (j = 0; j < n; ++j) {
                tot += a[i * n + j] * a[i * n + j];
                if (i != j) off += a[i * n + j] * a[i * n + j];
            }
        if (off <= 1e-30 * tot || off == 0.0) break;
        for (i = 0; i < n; ++i)
            for (j = i + 1; j < n; ++j) {
                double aij = a[i * n + j], th, tt, cs, sn;
                if (fabs(aij) < 1e-300) continue;
                th = (a[j * n + j] - a[i * n + i]) / (2.0 * aij);
                tt = (th >= 0 ? 1.0 : -1.0) / (fabs(th) + sqrt(th * th + 1.0));
                cs = 1.0 / sqrt(tt * tt + 1.0);
                sn = tt * cs;
                for (k = 0; k < n; ++k) {
                    double aki = a[k * n + i], akj = a[k * n + j];
                    a[k * n + i] = cs * aki - sn * akj;
                    a[k * n + j] = sn * aki + cs * akj;
                }
                for (k = 0; k < n; ++k) {
                    double aik = a[i * n + k], ajk = a[j * n + k];
                    a[i * n + k] = cs * aik - sn * ajk;
                    a[j * n + k] = sn * aik + cs * ajk;
                }
                for (k = 0; k < n; ++k) {
                    double vki = V[k * n + i], vkj = V[k * n + j];
                    V[k * n + i] = cs * vki - sn * vkj;
                    V[k * n + j] = sn * vki + cs * vkj;
                }
            }
    }
    for (i = 0; i < n; ++i) ev[i] = a[i * n + i];
}

/* Pseudo-inverse of the symmetric PSD matrix M (n x n) after column scaling;
 * out (n x n). Returns the rank, writes the 2-norm condition of the scaled
 * square root (1e300 when rank deficient). */
static int mft__cal_pinv(const double *M, int n, double *out, double *cond, double *work)
{
    double *a = work, *V = work + n * n, *ev = work + 2 * n * n, *sc = work + 2 * n * n + n;
    double emax = 0.0, emin = HUGE_VAL, thr;
    int i, j, k, rank = 0, nz = 0;
    for (i = 0; i < n; ++i) sc[i] = M[i * n + i] > 0.0 ? 1.0 / sqrt(M[i * n + i]) : 0.0;
    for (i = 0; i < n; ++i) nz += sc[i] > 0.0;
    for (i = 0; i < n; ++i)
        for (j = 0; j < n; ++j) a[i * n + j] = M[i * n + j] * sc[i] * sc[j];
    mft__cal_jacobi(a, n, ev, V);
    for (i = 0; i < n; ++i) if (ev[i] > emax) emax = ev[i];
    thr = emax * 1e-12;
    for (i = 0; i < n; ++i) {
        if (ev[i] > thr) { ++rank; if (ev[i] < emin) emin = ev[i]; }
    }
    for (i = 0; i < n; ++i)
        for (j = 0; j < n; ++j) {
            double s = 0.0;
            for (k = 0; k < n; ++k)
                if (ev[k] > thr) s += V[i * n + k] * V[j * n + k] / ev[k];
            out[i * n + j] = s * sc[i] * sc[j];
        }
    if (cond) *cond = (rank == nz && rank > 0) ? sqrt(emax / emin) : 1e300;
    return rank;
}

static int mft__cal_chol_solve(double *A, int n, double *b)
{
    int i, j, k;
    for (j = 0; j < n; ++j) {
        double s = A[j * n + j];
        for (k = 0; k < j; ++k) s -= A[j * n + k] * A[j * n + k];
        if (!(s > 0.0)) return 0;
        A[j * n + j] = sqrt(s);
        for (i = j + 1; i < n; ++i) {
            double t = A[i * n + j];
            for (k = 0; k < j; ++k) t -= A[i * n + k] * A[j * n + k];
            A[i * n + j] = t / A[j * n + j];
        }
    }
    for (i = 0; i < n; ++i) {
        double s = b[i];
        for (k = 0; k < i; ++k) s -= A[i * n + k] * b[k];
        b[i] = s / A[i * n + i];
    }
    for (i = n - 1; i >= 0; --i) {
        double s = b[i];
        for (k = i + 1; k < n; ++k) s -= A[k * n + i] * b[k];
        b[i] = s / A[i * n + i];
    }
    return 1;
}

static double mft__cal_dot(const double *a, const double *b, int n)
{
    double s = 0.0;
    int i;
    for (i = 0; i < n; ++i) s += a[i] * b[i];
    return s;
}

/* Forward-difference Jacobian at theta (resid already called at theta with -1). */
static void mft__cal_jac(mft_cal_resid_fn resid, void *user, int np, int m, const double *theta,
                         const double *step, const double *r, double *J, double *th, double *rt)
{
    int j, i;
    for (j = 0; j < np; ++j) {
        double h = step[j];
        if (h == 0.0) { /* held fixed */
            for (i = 0; i < m; ++i) J[(size_t)i * np + j] = 0.0;
            continue;
        }
        memcpy(th, theta, sizeof(double) * (size_t)np);
        th[j] += h;
        if (resid(user, th, j, rt) != MFT_OK) {
            h = -h;
            th[j] = theta[j] + h;
            if (resid(user, th, j, rt) != MFT_OK) {
                for (i = 0; i < m; ++i) J[(size_t)i * np + j] = 0.0;
                continue;
            }
        }
        for (i = 0; i < m; ++i) J[(size_t)i * np + j] = (rt[i] - r[i]) / h;
    }
}

MFT__DEF int mft_cal_lsq(mft_cal_resid_fn resid, void *user, int np, int m, double *theta,
                         const double *step, int max_iter, double *cov_unscaled,
                         mft_cal_lsq_info *info, void *alloc_ctx)
{
    double *J, *r, *rt, *th, *JTJ, *A, *g, *work, rss, lambda = 1e-3;
    int it, i, j, k, rc, at_theta;
    size_t need;
    if (!resid || !theta || !step || np < 1 || np > MFT_CAL_MAX_PARAMS || m < 1) return MFT_ERR_ARG;
    need = (size_t)m * np + 2 * (size_t)m + 4 * (size_t)np * np + 4 * (size_t)np + 16;
    J = (double *)MFT_MALLOC(sizeof(double) * need, alloc_ctx);
    if (!J) return MFT_ERR_NOMEM;
    r = J + (size_t)m * np;
    rt = r + m;
    JTJ = rt + m;
    A = JTJ + np * np;
    work = A + np * np; /* 2 np^2 + 2 np */
    th = work + 2 * np * np + 2 * np;
    g = th + np;
    (void)g;
    rc = resid(user, theta, -1, r);
    if (rc != MFT_OK) { MFT_FREE(J, alloc_ctx); return rc; }
    rss = mft__cal_dot(r, r, m);
    at_theta = 1;
    if (info) memset(info, 0, sizeof *info);
    for (it = 0; it < max_iter; ++it) {
        double gv[MFT_CAL_MAX_PARAMS], dl[MFT_CAL_MAX_PARAMS], gain = 0.0;
        int tries, accepted = 0;
        if (!at_theta) { (void)resid(user, theta, -1, r); at_theta = 1; }
        mft__cal_jac(resid, user, np, m, theta, step, r, J, th, rt);
        for (i = 0; i < np; ++i) {
            for (j = 0; j <= i; ++j) {
                double s = 0.0;
                for (k = 0; k < m; ++k) s += J[(size_t)k * np + i] * J[(size_t)k * np + j];
                JTJ[i * np + j] = JTJ[j * np + i] = s;
            }
            gv[i] = 0.0;
            for (k = 0; k < m; ++k) gv[i] += J[(size_t)k * np + i] * r[k];
        }
        for (tries = 0; tries < 12 && !accepted; ++tries) {
            double rssn;
            memcpy(A, JTJ, sizeof(double) * (size_t)np * np);
            for (i = 0; i < np; ++i) {
                A[i * np + i] += lambda * (JTJ[i * np + i] > 0.0 ? JTJ[i * np + i] : 1.0) + 1e-300;
                dl[i] = -gv[i];
            }
            if (!mft__cal_chol_solve(A, np, dl)) { lambda *= 4.0; continue; }
            for (i = 0; i < np; ++i) th[i] = theta[i] + dl[i];
            at_theta = 0;
            if (resid(user, th, -1, rt) == MFT_OK && (rssn = mft__cal_dot(rt, rt, m)) < rss) {
                gain = (rss - rssn) / (rss > 0.0 ? rss : 1.0);
                memcpy(theta, th, sizeof(double) * (size_t)np);
                memcpy(r, rt, sizeof(double) * (size_t)m);
                rss = rssn;
                at_theta = 1;
                accepted = 1;
                lambda = lambda / 3.0 > 1e-9 ? lambda / 3.0 : 1e-9;
            } else lambda *= 4.0;
        }
        if (info) info->iterations = it + 1;
        if (!accepted || gain < 1e-9) break;
    }
    if (!at_theta) (void)resid(user, theta, -1, r);
    if (info) info->rss = rss;
    if (cov_unscaled || info) {
        double cond = 0.0;
        int rank;
        mft__cal_jac(resid, user, np, m, theta, step, r, J, th, rt);
        (void)resid(user, theta, -1, r);
        for (i = 0; i < np; ++i)
            for (j = 0; j <= i; ++j) {
                double s = 0.0;
                for (k = 0; k < m; ++k) s += J[(size_t)k * np + i] * J[(size_t)k * np + j];
                JTJ[i * np + j] = JTJ[j * np + i] = s;
            }
        rank = mft__cal_pinv(JTJ, np, A, &cond, work);
        if (cov_unscaled) memcpy(cov_unscaled, A, sizeof(double) * (size_t)np * np);
        if (info) { info->rank = rank; info->cond = cond; }
    }
    MFT_FREE(J, alloc_ctx);
    return MFT_OK;
}

/* ---- >>calibration-fit : parameter vector of the loop ------------------ */
/* theta = [law (5: k1, f1, k3, ws, f2 | 1: k1)] [eta_0..eta_{J-2}] [effects]
 * (f1, f2 are the apparent snap forces per length: with gravity they refer
 * to the mean fold load, with friction they include the friction force)
 * with l1 = f1/k1, l2 = ws + f2/k3 (ws: the open stable phase), k2 =
 * (f2 - f1)/(l2 - l1). The branch parameters k1, k3, ws move with
 * Levenberg-Marquardt; the instability forces f1, f2 (which the data fix
 * only within the force steps that bracket each snap) by a 1-D scan of the
 * training RSS; specimen force scales
 * a_j = exp(eta_j), eta_{J-1} = -sum (so the law is the geometric-mean
 * specimen); creep tau enters as ln tau. */
typedef struct mft__cal_fit {
    const mft_cal_data    *d;
    const mft_cal_options *opt;
    int    nlaw, neta, np;
    int    use[MFT_CAL_P_COUNT], pidx[MFT_CAL_P_COUNT];
    int    folds;
    double R, gsign;
    int   *set;      /* (ntrial) 0 training, 1 held out                         */
    int    which;    /* set covered by the residual                             */
    int   *row0;     /* (ntrial) offset in the residual vector, -1 if not in it */
    int    m;
    double *pred;    /* (n) predictions at the last base theta                  */
    double  delta;   /* > 0: pseudo-Huber residuals with this scale [mm]        */
    double *tmp;     /* (longest trial)                                         */
} mft__cal_fit;

static int mft__cal_law_from(const double *th, int nlaw, mft_law *law)
{
    double k[3], b[2];
    if (nlaw == 1) return th[0] > 0.0 ? mft_law_linear(law, th[0]) : MFT_ERR_LAW;
    if (!(th[0] > 0.0 && th[1] > 0.0 && th[2] > 0.0)) return MFT_ERR_LAW;
    b[0] = th[1] / th[0];
    b[1] = th[3] + th[4] / th[2];
    if (!(b[1] > b[0])) return MFT_ERR_LAW;
    k[0] = th[0];
    k[1] = (th[4] - th[1]) / (b[1] - b[0]);
    k[2] = th[2];
    return mft_law_init(law, 3, k, b);
}

static double mft__cal_eta(const mft__cal_fit *F, const double *th, int spec)
{
    int j;
    double s = 0.0;
    if (F->neta == 0) return 0.0;
    if (spec < F->neta) return th[F->nlaw + spec];
    for (j = 0; j < F->neta; ++j) s -= th[F->nlaw + j];
    return s;
}

static int mft__cal_model(const mft__cal_fit *F, const double *th, int spec, mft_cft_model *m)
{
    int p;
    double tl[5];
    memset(m, 0, sizeof *m);
    memcpy(tl, th, sizeof(double) * (size_t)F->nlaw);
    if (F->nlaw == 5 && F->use[MFT_CAL_P_WEIGHT]) {
        /* with gravity, f1 and f2 refer to the mean fold load F + W (n+1)/2 */
        double sh = F->gsign * th[F->pidx[MFT_CAL_P_WEIGHT]] * (F->folds + 1) / (4.0 * MFT__PI * F->R);
        tl[1] += sh;
        tl[4] += sh;
    }
    if (F->nlaw == 5 && F->use[MFT_CAL_P_FRICTION]) {
        /* with friction, f1 and f2 are the apparent snap forces: the fold
         * snaps open at Lc f1 + Ff and closed at Lc f2 - Ff */
        double sh = th[F->pidx[MFT_CAL_P_FRICTION]] / (2.0 * MFT__PI * F->R);
        tl[1] -= sh;
        tl[4] += sh;
    }
    if (mft__cal_law_from(tl, F->nlaw, &m->law) != MFT_OK) return MFT_ERR_LAW;
    m->folds = F->folds;
    m->R = F->R;
    m->gravity_sign = F->gsign;
    m->force_scale = exp(mft__cal_eta(F, th, spec));
    for (p = 0; p < MFT_CAL_P_COUNT; ++p)
        m->effect[p] = F->use[p] ? th[F->pidx[p]] : 0.0;
    if (F->use[MFT_CAL_P_CREEP_TAU]) m->effect[MFT_CAL_P_CREEP_TAU] = exp(th[F->pidx[MFT_CAL_P_CREEP_TAU]]);
    if (m->effect[MFT_CAL_P_WEIGHT] < 0.0 || m->effect[MFT_CAL_P_DAMPING] < 0.0 ||
        m->effect[MFT_CAL_P_FRICTION] < 0.0 || m->effect[MFT_CAL_P_CREEP_K] < 0.0)
        return MFT_ERR_ARG;
    return MFT_OK;
}

static int mft__cal_sim_trial(const mft__cal_fit *F, const double *th, int tr, double *u)
{
    const mft_cal_data *d = F->d;
    int a = d->trial_start[tr], n = d->trial_start[tr + 1] - a, rc;
    mft_cft_model m;
    rc = mft__cal_model(F, th, d->trial_spec[tr], &m);
    if (rc) return rc;
    if (F->opt && F->opt->forward)
        return F->opt->forward(F->opt->forward_user, d, tr, &m.law, m.force_scale, m.effect, u);
    return mft_cft_simulate(&m, n, d->col[MFT_CAL_COL_T] ? d->col[MFT_CAL_COL_T] + a : NULL,
                            d->col[MFT_CAL_COL_F] + a, u, NULL);
}

static int mft__cal_resid(void *user, const double *th, int changed, double *r)
{
    mft__cal_fit *F = (mft__cal_fit *)user;
    const mft_cal_data *d = F->d;
    int tr, i, rc;
    for (tr = 0; tr < d->ntrial; ++tr) {
        int a = d->trial_start[tr], n = d->trial_start[tr + 1] - a, need = 1;
        double *dst;
        if (F->row0[tr] < 0) continue;
        if (changed >= F->nlaw && changed < F->nlaw + F->neta) {
            int sp = d->trial_spec[tr];
            need = (sp == changed - F->nlaw) || sp >= F->neta;
        }
        dst = changed < 0 ? F->pred + a : (need ? F->tmp : F->pred + a);
        if (need) {
            rc = mft__cal_sim_trial(F, th, tr, dst);
            if (rc) return rc;
        }
        for (i = 0; i < n; ++i) {
            double e = dst[i] - d->col[MFT_CAL_COL_U][a + i];
            if (!mft__finite(e)) return MFT_ERR_NONFINITE;
            if (F->delta > 0.0) { /* sign(e) sqrt(2 rho(e)), rho pseudo-Huber */
                double q = e / F->delta, rho = F->delta * F->delta * (sqrt(1.0 + q * q) - 1.0);
                e = e < 0.0 ? -sqrt(2.0 * rho) : sqrt(2.0 * rho);
            }
            r[F->row0[tr] + i] = e;
        }
    }
    return MFT_OK;
}

static void mft__cal_select(mft__cal_fit *F, int which)
{
    int tr;
    F->which = which;
    F->m = 0;
    for (tr = 0; tr < F->d->ntrial; ++tr) {
        if (F->set[tr] == which) {
            F->row0[tr] = F->m;
            F->m += F->d->trial_start[tr + 1] - F->d->trial_start[tr];
        } else F->row0[tr] = -1;
    }
}

static void mft__cal_layout(mft__cal_fit *F, const int use[MFT_CAL_P_COUNT])
{
    int p;
    F->np = F->nlaw + F->neta;
    for (p = 0; p < MFT_CAL_P_COUNT; ++p) {
        F->use[p] = use[p];
        F->pidx[p] = use[p] ? F->np++ : -1;
    }
}

/* which trials are held out: one trial per specimen (rotating) when every
 * specimen has two or more, else every third specimen, else every third
 * trial. Returns 1 when whole specimens are held out. */
static int mft__cal_split(const mft_cal_data *d, int *set)
{
    int tr, sp, all2 = 1, any = 0;
    for (sp = 0; sp < d->nspec; ++sp) {
        int cnt = 0;
        for (tr = 0; tr < d->ntrial; ++tr) cnt += d->trial_spec[tr] == sp;
        if (cnt < 2) all2 = 0;
    }
    for (tr = 0; tr < d->ntrial; ++tr) set[tr] = 0;
    if (all2) {
        for (sp = 0; sp < d->nspec; ++sp) {
            int cnt = 0, k = 0, pick;
            for (tr = 0; tr < d->ntrial; ++tr) cnt += d->trial_spec[tr] == sp;
            pick = sp % cnt;
            for (tr = 0; tr < d->ntrial; ++tr)
                if (d->trial_spec[tr] == sp) { if (k == pick) set[tr] = 1; ++k; }
        }
        return 0;
    }
    if (d->nspec >= 3) {
        for (tr = 0; tr < d->ntrial; ++tr) set[tr] = d->trial_spec[tr] % 3 == 2;
        return 1;
    }
    for (tr = 0; tr < d->ntrial; ++tr) if ((set[tr] = (d->ntrial >= 2 && tr % 3 == 2 % d->ntrial))) any = 1;
    if (!any && d->ntrial >= 2) set[d->ntrial - 1] = 1;
    return 0;
}

/* ---- >>calibration-stats ------------------------------------------------ */
static void mft__cal_sort(double *v, int n)
{
    int i, j;
    for (i = 1; i < n; ++i) {
        double x = v[i];
        for (j = i - 1; j >= 0 && v[j] > x; --j) v[j + 1] = v[j];
        v[j + 1] = x;
    }
}
static double mft__cal_median(double *v, int n) /* sorts v */
{
    if (n <= 0) return 0.0;
    mft__cal_sort(v, n);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
/* quicker median for big arrays: nth element by partial quickselect */
static double mft__cal_select_k(double *v, int n, int k)
{
    int lo = 0, hi = n - 1;
    while (lo < hi) {
        double piv = v[(lo + hi) / 2];
        int i = lo, j = hi;
        while (i <= j) {
            while (v[i] < piv) ++i;
            while (v[j] > piv) --j;
            if (i <= j) { double t = v[i]; v[i] = v[j]; v[j] = t; ++i; --j; }
        }
        if (k <= j) hi = j;
        else if (k >= i) lo = i;
        else break;
    }
    return v[k];
}
static double mft__cal_robust_sd(double *v, int n)
{
    double med;
    int i;
    if (n < 2) return 0.0;
    med = mft__cal_select_k(v, n, n / 2);
    for (i = 0; i < n; ++i) v[i] = fabs(v[i] - med);
    return 1.4826 * mft__cal_select_k(v, n, n / 2);
}

/* noise SD and lag-1 correlation from repeated samples at one force level:
 * var(u_i - u_{i-1}) = 2 s^2 (1 - rho), var(u_i - u_{i-2}) = 2 s^2 (1 - rho^2);
 * without repeats, second differences assuming white noise. */
static void mft__cal_noise(const mft_cal_data *d, double *work, double *sd, double *rho)
{
    const double *F = d->col[MFT_CAL_COL_F], *u = d->col[MFT_CAL_COL_U];
    int tr, i, n1 = 0, n2 = 0;
    double *d1 = work, *d2 = work + d->n, s1, s2, r;
    for (tr = 0; tr < d->ntrial; ++tr)
        for (i = d->trial_start[tr] + 1; i < d->trial_start[tr + 1]; ++i) {
            if (F[i] == F[i - 1]) {
                d1[n1++] = u[i] - u[i - 1];
                if (i - 2 >= d->trial_start[tr] && F[i - 2] == F[i]) d2[n2++] = u[i] - u[i - 2];
            }
        }
    if (n1 >= 20 && n2 >= 20) {
        s1 = mft__cal_robust_sd(d1, n1);
        s2 = mft__cal_robust_sd(d2, n2);
        r = s1 > 0.0 ? s2 * s2 / (s1 * s1) - 1.0 : 0.0;
        r = r < -0.5 ? -0.5 : (r > 0.95 ? 0.95 : r);
        *rho = r;
        *sd = s1 / sqrt(2.0 * (1.0 - r));
        return;
    }
    n1 = 0;
    for (tr = 0; tr < d->ntrial; ++tr)
        for (i = d->trial_start[tr] + 2; i < d->trial_start[tr + 1]; ++i)
            d1[n1++] = u[i] - 2.0 * u[i - 1] + u[i - 2];
    *rho = 0.0;
    *sd = n1 >= 2 ? mft__cal_robust_sd(d1, n1) / sqrt(6.0) : 0.0;
}

/* Ljung-Box on the AR(1)-prewhitened residual, lags 1..10, Wilson-Hilferty p. */
static double mft__cal_whiteness(const mft__cal_fit *F, const double *r, double rho)
{
    const mft_cal_data *d = F->d;
    double ac[11], den = 0.0, Q = 0.0, z, k = 9.0;
    int tr, i, L, N = 0;
    for (L = 0; L <= 10; ++L) ac[L] = 0.0;
    for (tr = 0; tr < d->ntrial; ++tr) {
        int n = d->trial_start[tr + 1] - d->trial_start[tr], o = F->row0[tr];
        double mean = 0.0;
        if (o < 0 || n < 12) continue;
        for (i = 1; i < n; ++i) mean += r[o + i] - rho * r[o + i - 1];
        mean /= (n - 1);
        for (i = 1; i < n; ++i) {
            double vi = r[o + i] - rho * r[o + i - 1] - mean;
            den += vi * vi;
            ++N;
            for (L = 1; L <= 10 && i - L >= 1; ++L)
                ac[L] += vi * (r[o + i - L] - rho * r[o + i - L - 1] - mean);
        }
    }
    if (N < 30 || den <= 0.0) return 1.0;
    for (L = 1; L <= 10; ++L) Q += (ac[L] / den) * (ac[L] / den) / (double)(N - L);
    Q *= (double)N * (N + 2.0);
    z = (pow(Q / k, 1.0 / 3.0) - (1.0 - 2.0 / (9.0 * k))) / sqrt(2.0 / (9.0 * k));
    return 0.5 * erfc(z / sqrt(2.0));
}

/* held-out RMS over all held-out rows and its spread over held-out trials */
static void mft__cal_rms(const mft__cal_fit *F, const double *r, double *rms, double *sd)
{
    const mft_cal_data *d = F->d;
    double ss = 0.0, s1 = 0.0, s2 = 0.0;
    int tr, i, nt = 0;
    for (tr = 0; tr < d->ntrial; ++tr) {
        int n = d->trial_start[tr + 1] - d->trial_start[tr], o = F->row0[tr];
        double t = 0.0;
        if (o < 0) continue;
        for (i = 0; i < n; ++i) t += r[o + i] * r[o + i];
        ss += t;
        t = sqrt(t / (n > 0 ? n : 1));
        s1 += t;
        s2 += t * t;
        ++nt;
    }
    *rms = F->m > 0 ? sqrt(ss / F->m) : 0.0;
    *sd = nt > 1 ? sqrt(fabs(s2 - s1 * s1 / nt) / (nt - 1)) : 0.0;
}

/* ---- >>calibration-s10 : median over specimens, branch fits ------------- */
typedef struct mft__cal_pt { double f, w; int unit; } mft__cal_pt;

typedef struct mft__cal_s10w {
    mft__cal_pt *ext, *opn;
    int next, nopn;
    double *b1, *b1w, *b2, *b2w; /* instability bracket mid-points and widths */
    int *b1u, *b2u, nb1, nb2;
    int nunit;
    double *scratch;             /* 2 * 64 */
} mft__cal_s10w;

static unsigned mft__cal_rand(unsigned *s)
{
    *s = *s * 1664525u + 1013904223u;
    return *s >> 8;
}
static double mft__cal_urand(unsigned *s) { return (mft__cal_rand(s) + 0.5) / 16777216.0; }

/* median curve over units (with multiplicity cnt) in nb force bins, then a
 * least-squares line w = a + c f (a = 0 when origin). Returns 0 if too few. */
static int mft__cal_branch_fit(const mft__cal_pt *pt, int np, int nunit, const int *cnt, int origin,
                               double *a, double *c, double *cond)
{
    double fmin = HUGE_VAL, fmax = -HUGE_VAL, sf = 0, sw = 0, sff = 0, sfw = 0, m = 0;
    double vals[128], fs[128], sumw[64], sumf[64];
    int num[64], b, i, u, nb = 12, distinct = 0, used = 0;
    for (u = 0; u < nunit; ++u) distinct += cnt[u] > 0;
    for (i = 0; i < np; ++i) {
        if (cnt[pt[i].unit] == 0) continue;
        if (pt[i].f < fmin) fmin = pt[i].f;
        if (pt[i].f > fmax) fmax = pt[i].f;
    }
    if (!(fmax > fmin)) return 0;
    for (b = 0; b < nb; ++b) {
        double lo = fmin + (fmax - fmin) * b / nb, hi = fmin + (fmax - fmin) * (b + 1) / nb;
        int nv = 0, present = 0;
        for (u = 0; u < nunit; ++u) { sumw[u] = sumf[u] = 0.0; num[u] = 0; }
        for (i = 0; i < np; ++i) {
            if (pt[i].f < lo || (pt[i].f >= hi && b + 1 < nb) || cnt[pt[i].unit] == 0) continue;
            sumw[pt[i].unit] += pt[i].w;
            sumf[pt[i].unit] += pt[i].f;
            num[pt[i].unit]++;
        }
        for (u = 0; u < nunit; ++u) {
            int k;
            if (!num[u]) continue;
            ++present;
            for (k = 0; k < cnt[u] && nv < 128; ++k) {
                vals[nv] = sumw[u] / num[u];
                fs[nv] = sumf[u] / num[u];
                ++nv;
            }
        }
        if (present * 2 < distinct || nv == 0) continue;
        {
            double wm = mft__cal_median(vals, nv), fm = mft__cal_median(fs, nv);
            sf += fm; sw += wm; sff += fm * fm; sfw += fm * wm; m += 1.0;
            ++used;
        }
    }
    if (origin) {
        if (used < 1 || sff <= 0.0) return 0;
        *a = 0.0;
        *c = sfw / sff;
        if (cond) *cond = 1.0;
        return 1;
    }
    if (used < 2) return 0;
    {
        double det = m * sff - sf * sf, tr = m + sff, ev1, ev2, disc;
        if (!(det > 0.0)) return 0;
        *c = (m * sfw - sf * sw) / det;
        *a = (sw - *c * sf) / m;
        disc = sqrt(fabs(tr * tr / 4.0 - det));
        ev1 = tr / 2.0 + disc;
        ev2 = tr / 2.0 - disc;
        if (cond) *cond = ev2 > 0.0 ? sqrt(ev1 / ev2) : 1e300;
    }
    return 1;
}

static double mft__cal_bracket(const double *mid, const double *wid, const int *unit, int nb,
                               int nunit, const int *cnt, unsigned *rng, double *scratch)
{
    double *per = scratch, vals[128];
    int u, i, nv = 0, k;
    (void)per;
    for (u = 0; u < nunit; ++u) {
        double s = 0.0;
        int n = 0;
        if (!cnt[u]) continue;
        for (i = 0; i < nb; ++i)
            if (unit[i] == u) {
                s += mid[i] + (rng ? (mft__cal_urand(rng) - 0.5) * wid[i] : 0.0);
                ++n;
            }
        if (!n) continue;
        for (k = 0; k < cnt[u] && nv < 128; ++k) vals[nv++] = s / n;
    }
    return nv ? mft__cal_median(vals, nv) : HUGE_VAL;
}

/* p = k1, k2, k3, l1, l2; returns 2 trilinear, 1 linear, 0 failed */
static int mft__cal_s10_eval(const mft__cal_s10w *S, const int *cnt, unsigned *rng, double p[5],
                             double *f1o, double *f2o, double *cond)
{
    double a, c1, ws, c3, f1, f2;
    if (!mft__cal_branch_fit(S->ext, S->next, S->nunit, cnt, 1, &a, &c1, NULL) || !(c1 > 0.0))
        return 0;
    p[0] = 1.0 / c1;
    if (S->nb1 == 0 || S->nopn == 0) { p[1] = p[2] = p[3] = p[4] = 0.0; return 1; }
    if (!mft__cal_branch_fit(S->opn, S->nopn, S->nunit, cnt, 0, &ws, &c3, cond) || !(c3 > 0.0))
        return 0;
    f1 = mft__cal_bracket(S->b1, S->b1w, S->b1u, S->nb1, S->nunit, cnt, rng, S->scratch);
    f2 = mft__cal_bracket(S->b2, S->b2w, S->b2u, S->nb2, S->nunit, cnt, rng, S->scratch);
    if (f1 == HUGE_VAL || f2 == HUGE_VAL) return 0;
    p[2] = 1.0 / c3;
    p[3] = f1 * c1;
    p[4] = ws + c3 * f2;
    if (!(p[4] > p[3])) return 0;
    p[1] = (f2 - f1) / (p[4] - p[3]);
    *f1o = f1;
    *f2o = f2;
    return 2;
}

static int mft__cal_s10(const mft_cal_data *d, const mft_cal_options *opt, mft_cal_report *rep,
                        void *ctx)
{
    const double *F = d->col[MFT_CAL_COL_F], *u = d->col[MFT_CAL_COL_U];
    double Lc = 2.0 * MFT__PI * d->R, nf = (double)d->folds;
    mft__cal_s10w S;
    int tr, i, unit_is_spec = d->nspec >= 3, cnt[64], b, B, kind, nok = 0;
    double *mem, p[5], f1 = 0, f2 = 0, cond = 1.0, sum[5], sxy[25];
    unsigned rng = opt->seed ? opt->seed : 12345u;
    memset(&S, 0, sizeof S);
    S.nunit = unit_is_spec ? d->nspec : (d->ntrial < 64 ? d->ntrial : 64);
    if (S.nunit > 64) S.nunit = 64;
    mem = (double *)MFT_MALLOC(sizeof(double) * (6 * (size_t)d->n + 8 * (size_t)d->ntrial + 256), ctx);
    if (!mem) return MFT_ERR_NOMEM;
    S.ext = (mft__cal_pt *)mem;
    S.opn = S.ext + d->n;
    S.b1 = mem + 6 * (size_t)d->n;
    S.b1w = S.b1 + d->ntrial;
    S.b2 = S.b1w + d->ntrial;
    S.b2w = S.b2 + d->ntrial;
    S.b1u = (int *)(S.b2w + d->ntrial);
    S.b2u = S.b1u + 2 * d->ntrial;
    S.scratch = S.b2w + 4 * d->ntrial;
    for (tr = 0; tr < d->ntrial; ++tr) {
        int a0 = d->trial_start[tr], a1 = d->trial_start[tr + 1], unit, i1 = -1, i2 = -1;
        double umin = HUGE_VAL, umax = -HUGE_VAL, jump = 0.0, jthr, flo = -HUGE_VAL, fhi2 = HUGE_VAL;
        int ilast = -1;
        unit = unit_is_spec ? d->trial_spec[tr] : tr;
        if (unit >= 64) continue;
        for (i = a0; i < a1; ++i) {
            if (u[i] < umin) umin = u[i];
            if (u[i] > umax) umax = u[i];
            if (i > a0 && u[i] - u[i - 1] > jump) jump = u[i] - u[i - 1];
        }
        /* snaps: sample-to-sample jumps larger than a quarter of the largest
         * one, when that is at least 0.4 x range / folds (one fold's snap) */
        jthr = 0.25 * jump;
        if (jump > 0.4 * (umax - umin) / nf) {
            for (i = a0 + 1; i < a1; ++i) if (u[i] - u[i - 1] > jthr) { i1 = i; break; }
            for (i = i1 + 1; i1 >= 0 && i < a1; ++i) if (u[i] - u[i - 1] < -jthr) { i2 = i; break; }
            ilast = i1;
            for (i = i1 + 1; i < (i2 >= 0 ? i2 : a1); ++i) if (u[i] - u[i - 1] > jthr) ilast = i;
        }
        for (i = a0; i < (i1 >= 0 ? i1 : a1); ++i) {
            int settled = i + 1 >= a1 || F[i + 1] != F[i];
            if (i1 >= 0 && F[i] > flo) flo = F[i];
            if (i1 < 0 && i > a0 && F[i] < F[i - 1] - 1e-12) break; /* first loading only */
            if (settled && F[i] >= 0.0) {
                S.ext[S.next].f = F[i] / Lc;
                S.ext[S.next].w = u[i] / nf;
                S.ext[S.next].unit = unit;
                S.next++;
            }
        }
        if (i1 < 0) continue;
        S.b1[S.nb1] = 0.5 * (flo + F[i1]) / Lc;
        S.b1w[S.nb1] = fabs(F[i1] - flo) / Lc;
        S.b1u[S.nb1++] = unit;
        for (i = ilast + 1; i < (i2 >= 0 ? i2 : a1); ++i) {
            int settled = i + 1 >= a1 || F[i + 1] != F[i];
            if (F[i] < fhi2) fhi2 = F[i];
            if (settled) {
                S.opn[S.nopn].f = F[i] / Lc;
                S.opn[S.nopn].w = u[i] / nf;
                S.opn[S.nopn].unit = unit;
                S.nopn++;
            }
        }
        if (i2 >= 0) {
            S.b2[S.nb2] = 0.5 * (fhi2 + F[i2]) / Lc;
            S.b2w[S.nb2] = fabs(fhi2 - F[i2]) / Lc;
            S.b2u[S.nb2++] = unit;
        } else if (fhi2 < HUGE_VAL) {
            /* never closed again: the contraction instability lies below the
             * lowest force held open; one force step below it is used */
            double wf = fabs(F[i1] - flo);
            S.b2[S.nb2] = (fhi2 - 0.5 * wf) / Lc;
            S.b2w[S.nb2] = wf / Lc;
            S.b2u[S.nb2++] = unit;
            rep->s10_f2_bound = 1;
        }
    }
    if (S.nb2 == 0) S.nb1 = 0; /* no open branch seen: linear law */
    for (i = 0; i < S.nunit; ++i) cnt[i] = 1;
    kind = mft__cal_s10_eval(&S, cnt, NULL, p, &f1, &f2, &cond);
    rep->s10_units = S.nunit;
    if (!kind) { MFT_FREE(mem, ctx); return MFT_ERR_PARSE; }
    rep->s10_ok = 1;
    rep->s10_trilinear = kind == 2;
    rep->s10_cond = cond;
    rep->s10_f1 = f1;
    rep->s10_f2 = f2;
    for (i = 0; i < 5; ++i) rep->s10_p[i] = p[i];
    if (kind == 2) {
        double k[3], br[2];
        k[0] = p[0]; k[1] = p[1]; k[2] = p[2]; br[0] = p[3]; br[1] = p[4];
        if (mft_law_trilinear(&rep->s10_law, k, br) != MFT_OK) rep->s10_ok = 0;
    } else (void)mft_law_linear(&rep->s10_law, p[0]);
    /* bootstrap over units (specimens, or trials when fewer than 3 specimens) */
    B = opt->bootstrap > 0 ? opt->bootstrap : 200;
    for (i = 0; i < 5; ++i) sum[i] = 0.0;
    for (i = 0; i < 25; ++i) sxy[i] = 0.0;
    for (b = 0; b < B && S.nunit >= 3; ++b) {
        double q[5], g1, g2, cc;
        int j, k;
        for (j = 0; j < S.nunit; ++j) cnt[j] = 0;
        for (j = 0; j < S.nunit; ++j) cnt[mft__cal_rand(&rng) % (unsigned)S.nunit]++;
        if (mft__cal_s10_eval(&S, cnt, &rng, q, &g1, &g2, &cc) != kind) continue;
        ++nok;
        for (j = 0; j < 5; ++j) {
            sum[j] += q[j];
            for (k = 0; k < 5; ++k) sxy[j * 5 + k] += q[j] * q[k];
        }
    }
    for (i = 0; i < 25; ++i) rep->s10_cov[i] = 0.0;
    if (nok >= 10) {
        int j, k;
        double work[2 * 25 + 10], pv[25], cc;
        for (j = 0; j < 5; ++j)
            for (k = 0; k < 5; ++k)
                rep->s10_cov[j * 5 + k] = (sxy[j * 5 + k] - sum[j] * sum[k] / nok) / (nok - 1);
        for (j = 0; j < 5; ++j) rep->s10_sd[j] = sqrt(fabs(rep->s10_cov[j * 5 + j]));
        rep->s10_rank = mft__cal_pinv(rep->s10_cov, kind == 2 ? 5 : 1, pv, &cc, work);
    } else {
        for (i = 0; i < 5; ++i) rep->s10_sd[i] = -1.0;
        rep->s10_rank = 0;
    }
    MFT_FREE(mem, ctx);
    return MFT_OK;
}

/* ---- >>calibration-loop : residual analysis and effect selection -------- */
MFT__DEF mft_cal_options mft_cal_options_default(void)
{
    mft_cal_options o;
    memset(&o, 0, sizeof o);
    o.max_rounds = 3;
    o.screen = MFT_CAL_EFFECT_COUNT;
    o.max_iter = 20;
    o.min_gain = 0.05;
    o.bootstrap = 200;
    o.seed = 12345u;
    return o;
}

static const int mft__cal_eff_param[MFT_CAL_EFFECT_COUNT] = {
    MFT_CAL_P_DAMPING, MFT_CAL_P_FRICTION, MFT_CAL_P_WEIGHT, MFT_CAL_P_REST_OFFSET,
    MFT_CAL_P_COMPLIANCE, MFT_CAL_P_CREEP_K, MFT_CAL_P_SENSOR_OFFSET};
static const char *const mft__cal_pnames[MFT_CAL_P_COUNT] = {
    "damping_c", "friction_Ff", "gravity_W", "rest_offset_w0", "compliance_C",
    "creep_kv", "creep_ln_tau", "sensor_offset_d0"};

/* experiment that separates two effects */
static const char *mft__cal_separate(int a, int b)
{
    int lo = a < b ? a : b, hi = a < b ? b : a;
    if (lo == MFT_CAL_DAMPING && hi == MFT_CAL_CREEP)
        return "hold the force constant for several time constants: creep keeps relaxing with an instantaneous elastic part, damping has none";
    if (lo == MFT_CAL_DAMPING && hi == MFT_CAL_FRICTION)
        return "repeat the cycle at rates a decade apart: viscous hysteresis scales with rate, friction does not";
    if (lo == MFT_CAL_FRICTION && hi == MFT_CAL_CREEP)
        return "cycle at very slow and very fast rates: creep hysteresis vanishes at both extremes, friction does not";
    if (hi == MFT_CAL_GRAVITY || lo == MFT_CAL_GRAVITY)
        return "test the tube inverted (free end up) or horizontal: the gravity term changes sign or vanishes";
    if (lo == MFT_CAL_REST_OFFSET && hi == MFT_CAL_SENSOR_OFFSET)
        return "compress the tube into full fold contact: a rest offset vanishes in contact, a sensor offset does not";
    if (lo == MFT_CAL_REST_OFFSET || hi == MFT_CAL_COMPLIANCE || lo == MFT_CAL_COMPLIANCE)
        return "test tubes with different fold counts, or a rigid dummy in the clamp: fold terms scale with the fold count, the series spring does not";
    return "add load reversals, force holds and compression into fold contact, at two rates a decade apart";
}

typedef struct mft__cal_run {
    mft__cal_fit F;
    double nom[MFT_CAL_P_COUNT], step_nom[MFT_CAL_P_COUNT];
    double ratio, rho, noise_ref;
    double fscan;              /* scan step for the instability forces [N/mm] */
    double *r, *rb, *J, *th_tmp, *rt;
    void *ctx;
    int max_iter;
} mft__cal_run;

static void mft__cal_steps(const mft__cal_run *R, const mft__cal_fit *F, const double *th, double *step)
{
    int i, p;
    for (i = 0; i < F->nlaw; ++i) step[i] = 1e-4 * (fabs(th[i]) > 1e-3 ? fabs(th[i]) : 1e-3);
    if (F->nlaw == 5) step[1] = step[4] = 0.0; /* instability forces: scanned */
    for (i = F->nlaw; i < F->nlaw + F->neta; ++i) step[i] = 1e-4;
    for (p = 0; p < MFT_CAL_P_COUNT; ++p)
        if (F->use[p]) {
            double v = fabs(th[F->pidx[p]]), s = R->step_nom[p];
            step[F->pidx[p]] = p == MFT_CAL_P_CREEP_TAU ? 1e-3 : 1e-3 * (v > s ? v : s);
        }
}

/* copy theta between layouts; parameters new in `to` get their start values */
static void mft__cal_map(const mft__cal_fit *from, const double *tf, const mft__cal_fit *to,
                         double *tt, const double *init)
{
    int i, p;
    for (i = 0; i < to->nlaw + to->neta; ++i) tt[i] = tf[i];
    for (p = 0; p < MFT_CAL_P_COUNT; ++p)
        if (to->use[p]) tt[to->pidx[p]] = from->use[p] ? tf[from->pidx[p]] : init[p];
}

/* Scan theta[q] in steps h on the training set and move it to the centre of
 * the lowest-RSS plateau (the RSS is piecewise constant in an instability
 * force between force levels). Returns the plateau width. */
static double mft__cal_scan(mft__cal_run *R, mft__cal_fit *F, double *th, int q, double h)
{
    double vals[13], c, best;
    int k, kb, lo = 6, hi = 6, pass;
    for (pass = 0; pass < 6; ++pass) {
        c = th[q];
        best = HUGE_VAL;
        kb = 6;
        for (k = 0; k < 13; ++k) {
            th[q] = c + (k - 6) * h;
            vals[k] = mft__cal_resid(F, th, -1, R->rb) == MFT_OK ? mft__cal_dot(R->rb, R->rb, F->m) : HUGE_VAL;
            if (vals[k] < best || (vals[k] == best && abs(k - 6) < abs(kb - 6))) { best = vals[k]; kb = k; }
        }
        lo = hi = kb;
        while (lo > 0 && vals[lo - 1] <= best * (1.0 + 1e-12)) --lo;
        while (hi < 12 && vals[hi + 1] <= best * (1.0 + 1e-12)) ++hi;
        th[q] = c + (0.5 * (lo + hi) - 6) * h;
        if (lo > 0 && hi < 12) return (hi - lo + 1) * h;
    }
    return (hi - lo + 1) * h;
}

/* fit on the training set, evaluate on the held-out set */
static int mft__cal_stage_fit(mft__cal_run *R, mft__cal_fit *F, double *th, mft_cal_stage *st,
                              double *cov, mft_cal_lsq_info *info, double abort_rss)
{
    double step[MFT_CAL_MAX_PARAMS], s2, neff, wid[2] = {0.0, 0.0};
    int rc, i, N, cyc;
    mft__cal_select(F, 0);
    /* robust (pseudo-Huber) fits alternate with the instability-force scans,
     * so that samples on the wrong side of a mis-placed snap do not drag the
     * branch and effect parameters; the last fit is plain least squares */
    F->delta = 3.0 * (R->noise_ref > 0.0 ? R->noise_ref : 1e-3);
    for (cyc = 0; cyc < (F->nlaw == 5 ? 3 : 1); ++cyc) {
        mft__cal_steps(R, F, th, step);
        rc = mft_cal_lsq(mft__cal_resid, F, F->np, F->m, th, step, R->max_iter, NULL, info, R->ctx);
        if (rc) { F->delta = 0.0; return rc; }
        if (F->nlaw == 5 && R->fscan > 0.0) {
            /* the ring weight staggers the snaps: scan it with them */
            if (F->use[MFT_CAL_P_WEIGHT])
                (void)mft__cal_scan(R, F, th, F->pidx[MFT_CAL_P_WEIGHT], R->fscan * MFT__PI * F->R);
            wid[0] = mft__cal_scan(R, F, th, 1, R->fscan);
            wid[1] = mft__cal_scan(R, F, th, 4, R->fscan);
        }
        if (cyc == 0 && abort_rss > 0.0) {
            /* a candidate that does not reduce the robust training objective
             * of the current model after the first cycle is dropped (it
             * nests the current model, so a useful effect must) */
            rc = mft__cal_resid(F, th, -1, R->rb);
            if (rc || mft__cal_dot(R->rb, R->rb, F->m) > abort_rss) { F->delta = 0.0; return MFT_ERR_NOT_CONVERGED; }
        }
    }
    F->delta = 0.0;
    if (F->nlaw == 5 && R->fscan > 0.0) {
        wid[0] = mft__cal_scan(R, F, th, 1, R->fscan);
        wid[1] = mft__cal_scan(R, F, th, 4, R->fscan);
        (void)mft__cal_scan(R, F, th, 1, R->fscan / 12.0);
        (void)mft__cal_scan(R, F, th, 4, R->fscan / 12.0);
    }
    mft__cal_steps(R, F, th, step);
    if (F->nlaw == 5 && (F->use[MFT_CAL_P_DAMPING] || F->use[MFT_CAL_P_CREEP_K])) {
        /* with a rate effect the snap time, hence the RSS, varies smoothly
         * with the instability forces: let the last fit move them too */
        step[1] = 1e-4 * fabs(th[1]) + 1e-7;
        step[4] = 1e-4 * fabs(th[4]) + 1e-7;
    }
    rc = mft_cal_lsq(mft__cal_resid, F, F->np, F->m, th, step, R->max_iter, cov, info, R->ctx);
    if (rc) return rc;
    N = F->m;
    neff = N * R->ratio;
    if (neff < F->np + 2.0) neff = F->np + 2.0;
    st->rss_train = info->rss;
    st->bic = neff * log(info->rss / N > 1e-300 ? info->rss / N : 1e-300) + F->np * log(neff);
    s2 = N > F->np ? info->rss / (N - F->np) : info->rss;
    if (cov) {
        for (i = 0; i < F->np * F->np; ++i) cov[i] *= s2 / R->ratio;
        if (F->nlaw == 5) { /* uniform within the plateau of the scan */
            cov[1 * F->np + 1] = wid[0] * wid[0] / 12.0;
            cov[4 * F->np + 4] = wid[1] * wid[1] / 12.0;
        }
    }
    mft__cal_select(F, 1);
    if (F->m > 0) {
        rc = mft__cal_resid(F, th, -1, R->r);
        if (rc) { mft__cal_select(F, 0); return rc; }
        mft__cal_rms(F, R->r, &st->rms, &st->rms_sd);
        st->white_p = mft__cal_whiteness(F, R->r, R->rho);
    } else {
        st->rms = sqrt(info->rss / N);
        st->rms_sd = 0.0;
        st->white_p = 1.0;
    }
    mft__cal_select(F, 0);
    return MFT_OK;
}

/* signature score of effect e at the current model: the fraction of the
 * training residual explained, to first order, by the effect's signature
 * after projecting out the current model's parameter directions. */
static double mft__cal_score(mft__cal_run *R, mft__cal_fit *cur, const double *thc, int e)
{
    mft__cal_fit G = *cur;
    double thg[MFT_CAL_MAX_PARAMS], step[MFT_CAL_MAX_PARAMS], JTJ[MFT_CAL_MAX_PARAMS * MFT_CAL_MAX_PARAMS],
        P[MFT_CAL_MAX_PARAMS * MFT_CAL_MAX_PARAMS], work[2 * MFT_CAL_MAX_PARAMS * MFT_CAL_MAX_PARAMS + 2 * MFT_CAL_MAX_PARAMS],
        js[MFT_CAL_MAX_PARAMS], x[MFT_CAL_MAX_PARAMS], rr = 0.0, rs = 0.0, ss = 0.0, cond;
    int use[MFT_CAL_P_COUNT], p, i, j, k, np = cur->np, m;
    double *s = R->rt, *r = R->rb, *J = R->J, nomv;
    mft__cal_select(cur, 0);
    m = cur->m;
    if (mft__cal_resid(cur, thc, -1, r)) return 0.0;
    mft__cal_steps(R, cur, thc, step);
    mft__cal_jac(mft__cal_resid, cur, np, m, thc, step, r, J, R->th_tmp, s);
    for (p = 0; p < MFT_CAL_P_COUNT; ++p) use[p] = cur->use[p];
    p = mft__cal_eff_param[e];
    use[p] = 1;
    if (e == MFT_CAL_CREEP) use[MFT_CAL_P_CREEP_TAU] = 1;
    mft__cal_layout(&G, use);
    {
        /* a small step: the signature of the branches, not of snaps that a
         * large step would move across force levels */
        double init[MFT_CAL_P_COUNT];
        memcpy(init, R->nom, sizeof init);
        init[p] *= 0.01;
        mft__cal_map(cur, thc, &G, thg, init);
        nomv = init[p];
    }
    G.pred = cur->pred; /* shares the cache; base recomputed below */
    mft__cal_select(&G, 0);
    if (mft__cal_resid(&G, thg, -1, s) != MFT_OK) { (void)mft__cal_resid(cur, thc, -1, r); return 0.0; }
    for (i = 0; i < m; ++i) s[i] = (s[i] - r[i]) / nomv;
    (void)mft__cal_resid(cur, thc, -1, r);
    for (i = 0; i < np; ++i) {
        js[i] = 0.0;
        for (k = 0; k < m; ++k) js[i] += J[(size_t)k * np + i] * s[k];
        for (j = 0; j <= i; ++j) {
            double t = 0.0;
            for (k = 0; k < m; ++k) t += J[(size_t)k * np + i] * J[(size_t)k * np + j];
            JTJ[i * np + j] = JTJ[j * np + i] = t;
        }
    }
    (void)mft__cal_pinv(JTJ, np, P, &cond, work);
    for (i = 0; i < np; ++i) {
        x[i] = 0.0;
        for (j = 0; j < np; ++j) x[i] += P[i * np + j] * js[j];
    }
    for (k = 0; k < m; ++k) {
        /* residuals clipped at 3 noise SD: samples beside a mis-placed snap
         * would otherwise swamp every smooth signature */
        double sp = s[k], rc = r[k], cl = 3.0 * (R->noise_ref > 0.0 ? R->noise_ref : 1e-3);
        rc = rc > cl ? cl : (rc < -cl ? -cl : rc);
        for (i = 0; i < np; ++i) sp -= J[(size_t)k * np + i] * x[i];
        rr += rc * rc;
        rs += rc * sp;
        ss += sp * sp;
    }
    return (rr > 0.0 && ss > 0.0) ? rs * rs / (rr * ss) : 0.0;
}

static void mft__cal_fill_params(mft_cal_report *rep, const mft_cal_data *d, const mft__cal_fit *F,
                                 const double *th, const double *cov)
{
    static const char *const lawn[5] = {"k1", "f1", "k3", "w_open", "f2"};
    int i, p, n = 0;
    for (i = 0; i < F->nlaw; ++i) {
        snprintf(rep->pname[n], sizeof rep->pname[0], "%s", lawn[i]);
        rep->pval[n] = th[i];
        rep->psd[n] = sqrt(fabs(cov[i * F->np + i]));
        ++n;
    }
    for (i = 0; i < F->neta; ++i) {
        snprintf(rep->pname[n], sizeof rep->pname[0], "eta_specimen_%d", d->spec_id[i]);
        rep->pval[n] = th[F->nlaw + i];
        rep->psd[n] = sqrt(fabs(cov[(F->nlaw + i) * F->np + F->nlaw + i]));
        ++n;
    }
    for (p = 0; p < MFT_CAL_P_COUNT; ++p)
        if (F->use[p]) {
            int q = F->pidx[p];
            snprintf(rep->pname[n], sizeof rep->pname[0], "%s", mft__cal_pnames[p]);
            rep->pval[n] = th[q];
            rep->psd[n] = sqrt(fabs(cov[q * F->np + q]));
            ++n;
        }
    rep->np = n;
    {
        mft_cft_model m;
        if (mft__cal_model(F, th, 0, &m) == MFT_OK) rep->law = m.law;
        else (void)mft__cal_law_from(th, F->nlaw, &rep->law);
    }
    for (p = 0; p < MFT_CAL_P_COUNT; ++p) rep->effect[p] = F->use[p] ? th[F->pidx[p]] : 0.0;
    if (F->use[MFT_CAL_P_CREEP_TAU]) rep->effect[MFT_CAL_P_CREEP_TAU] = exp(th[F->pidx[MFT_CAL_P_CREEP_TAU]]);
}

static void mft__cal_setup(const mft_cal_data *d, mft__cal_fit *F, int nlaw, int *set, int *row0,
                           double *pred, double *tmp, const mft_cal_options *opt, int *by_spec)
{
    int tr, sp;
    memset(F, 0, sizeof *F);
    F->d = d;
    F->opt = opt;
    F->nlaw = nlaw;
    F->folds = d->folds;
    F->R = d->R;
    F->set = set;
    F->row0 = row0;
    F->pred = pred;
    F->tmp = tmp;
    F->gsign = d->gravity == MFT_CAL_GRAVITY_FREE_END_DOWN ? 1.0
             : (d->gravity == MFT_CAL_GRAVITY_FREE_END_UP ? -1.0 : 0.0);
    *by_spec = mft__cal_split(d, F->set);
    F->neta = 0;
    if (!*by_spec && d->nspec >= 2) {
        int ok = 1;
        for (sp = 0; sp < d->nspec; ++sp) {
            int has = 0;
            for (tr = 0; tr < d->ntrial; ++tr) has |= d->trial_spec[tr] == sp && F->set[tr] == 0;
            if (!has) ok = 0;
        }
        if (ok) F->neta = d->nspec - 1;
    }
}

static int mft__cal_check(const mft_cal_data *d, const mft_cal_options *opt, char *msg, size_t cap)
{
    if (!d || d->n < 1 || d->ntrial < 1) { snprintf(msg, cap, "no data"); return MFT_ERR_ARG; }
    if (d->control != 0) {
        snprintf(msg, cap, "displacement control is not modelled yet (only control: force)");
        return MFT_ERR_UNSUPPORTED;
    }
    if (d->structure == 1 && !opt->forward) {
        snprintf(msg, cap, "structure: mft needs an MFT forward model (set mft_cal_options.forward); the built-in model is the CFT");
        return MFT_ERR_UNSUPPORTED;
    }
    if (d->folds < 1 || !(d->R > 0.0)) {
        snprintf(msg, cap, "a CFT file must declare '# folds: N' and '# R: radius'");
        return MFT_ERR_ARG;
    }
    if (d->nspec > MFT_CAL_MAX_SPEC) {
        snprintf(msg, cap, "more than %d specimens", MFT_CAL_MAX_SPEC);
        return MFT_ERR_CAPACITY;
    }
    return MFT_OK;
}

MFT__DEF int mft_cal_run(const mft_cal_data *d, const mft_cal_options *opt_in, mft_cal_report *rep)
{
    mft_cal_options opt = opt_in ? *opt_in : mft_cal_options_default();
    mft__cal_run R;
    mft__cal_fit *F = &R.F;
    int tr, i, p, e, by_spec, maxlen = 0, rc, nlaw, round, *iset, *row0, tried[MFT_CAL_EFFECT_COUNT];
    double *mem, *pred, *tmp, th[MFT_CAL_MAX_PARAMS], cov[MFT_CAL_MAX_PARAMS * MFT_CAL_MAX_PARAMS], sd, rho,
        Frange, urange, dtm = 1.0, S, fmin = HUGE_VAL, fmax = -HUGE_VAL, umin = HUGE_VAL, umax = -HUGE_VAL;
    mft_cal_lsq_info info;
    mft_cal_stage st;
    size_t need;
    if (!rep) return MFT_ERR_ARG;
    memset(rep, 0, sizeof *rep);
    rep->noise_declared = -1.0;
    if (opt.max_rounds <= 0) opt.max_rounds = 3;
    if (opt.max_rounds > MFT_CAL_EFFECT_COUNT) opt.max_rounds = MFT_CAL_EFFECT_COUNT;
    if (opt.screen <= 0) opt.screen = MFT_CAL_EFFECT_COUNT;
    if (opt.max_iter <= 0) opt.max_iter = 20;
    if (!(opt.min_gain > 0.0)) opt.min_gain = 0.05;
    rc = mft__cal_check(d, &opt, rep->message, sizeof rep->message);
    if (rc) return rc;
    for (tr = 0; tr < d->ntrial; ++tr) {
        int n = d->trial_start[tr + 1] - d->trial_start[tr];
        if (n > maxlen) maxlen = n;
    }
    need = 5 * (size_t)d->n + (size_t)maxlen + (size_t)d->n * MFT_CAL_MAX_PARAMS + MFT_CAL_MAX_PARAMS +
           (size_t)d->ntrial * 2 + 16;
    mem = (double *)MFT_MALLOC(sizeof(double) * need, opt.alloc_ctx);
    if (!mem) return MFT_ERR_NOMEM;
    memset(&R, 0, sizeof R);
    R.ctx = opt.alloc_ctx;
    R.max_iter = opt.max_iter;
    R.r = mem;
    R.rb = R.r + d->n;
    R.rt = R.rb + d->n;
    R.th_tmp = R.rt + d->n;
    R.J = R.th_tmp + MFT_CAL_MAX_PARAMS;
    pred = R.J + (size_t)d->n * MFT_CAL_MAX_PARAMS;
    tmp = pred + d->n;
    iset = (int *)(tmp + maxlen);
    row0 = iset + d->ntrial;
    mft__cal_noise(d, R.r, &sd, &rho);
    rep->noise_floor = sd;
    rep->noise_rho = rho;
    rep->noise_declared = d->noise_sd;
    R.noise_ref = d->noise_sd >= 0.0 ? d->noise_sd : sd;
    R.rho = rho > 0.0 ? rho : 0.0;
    R.ratio = (1.0 - R.rho) / (1.0 + R.rho);
    rep->n_eff_ratio = R.ratio;
    rc = mft__cal_s10(d, &opt, rep, opt.alloc_ctx);
    if (rc || !rep->s10_ok) {
        snprintf(rep->message, sizeof rep->message,
                 "S10 fit failed: no usable extension branch (need force ramps from F = 0 upward)");
        MFT_FREE(mem, opt.alloc_ctx);
        return rc ? rc : MFT_ERR_LAW;
    }
    nlaw = rep->s10_trilinear ? 5 : 1;
    mft__cal_setup(d, F, nlaw, iset, row0, pred, tmp, &opt, &by_spec);
    rep->holdout_specimens = by_spec;
    rep->nlaw_ = nlaw;
    mft__cal_select(F, 1);
    rep->ntest = F->m;
    mft__cal_select(F, 0);
    rep->ntrain = F->m;
    /* data scales for start values and difference steps */
    for (i = 0; i < d->n; ++i) {
        double f = d->col[MFT_CAL_COL_F][i], uu = d->col[MFT_CAL_COL_U][i];
        if (f < fmin) fmin = f;
        if (f > fmax) fmax = f;
        if (uu < umin) umin = uu;
        if (uu > umax) umax = uu;
    }
    Frange = fmax - fmin > 1e-9 ? fmax - fmin : 1.0;
    urange = umax - umin > 1e-9 ? umax - umin : 1.0;
    if (d->col[MFT_CAL_COL_T]) {
        int nd = 0;
        for (tr = 0; tr < d->ntrial; ++tr)
            for (i = d->trial_start[tr] + 1; i < d->trial_start[tr + 1]; ++i)
                R.rb[nd++] = d->col[MFT_CAL_COL_T][i] - d->col[MFT_CAL_COL_T][i - 1];
        if (nd > 0) dtm = mft__cal_select_k(R.rb, nd, nd / 2);
    }
    {
        int nd = 0;
        for (tr = 0; tr < d->ntrial; ++tr)
            for (i = d->trial_start[tr] + 1; i < d->trial_start[tr + 1]; ++i) {
                double df = fabs(d->col[MFT_CAL_COL_F][i] - d->col[MFT_CAL_COL_F][i - 1]);
                if (df > 1e-12) R.rb[nd++] = df;
            }
        R.fscan = nd > 0 ? mft__cal_select_k(R.rb, nd, nd / 2) / (3.0 * 2.0 * MFT__PI * d->R) : 0.0;
    }
    S = 2.0 * MFT__PI * d->R * rep->s10_p[0];
    R.nom[MFT_CAL_P_DAMPING] = 0.5 * S * dtm;
    R.nom[MFT_CAL_P_FRICTION] = 0.01 * Frange;
    R.nom[MFT_CAL_P_WEIGHT] = 0.01 * Frange / d->folds;
    R.nom[MFT_CAL_P_REST_OFFSET] = 0.01 * urange / d->folds;
    R.nom[MFT_CAL_P_COMPLIANCE] = 0.01 * urange / Frange;
    R.nom[MFT_CAL_P_CREEP_K] = 0.2 * rep->s10_p[0];
    R.nom[MFT_CAL_P_CREEP_TAU] = log(5.0 * dtm);
    R.nom[MFT_CAL_P_SENSOR_OFFSET] = 0.01 * urange;
    for (p = 0; p < MFT_CAL_P_COUNT; ++p) R.step_nom[p] = fabs(R.nom[p]);
    for (e = 0; e < MFT_CAL_EFFECT_COUNT; ++e) {
        rep->applicable[e] = 1;
        rep->tried_rms[e] = -1.0;
        tried[e] = 0;
    }
    if (!d->col[MFT_CAL_COL_T]) rep->applicable[MFT_CAL_DAMPING] = rep->applicable[MFT_CAL_CREEP] = 0;
    if (F->gsign == 0.0) rep->applicable[MFT_CAL_GRAVITY] = 0;
    /* baseline: the S10 law refined on the training trials */
    th[0] = rep->s10_p[0];
    if (nlaw == 5) {
        th[1] = rep->s10_f1;
        th[2] = rep->s10_p[2];
        th[3] = rep->s10_p[4] - rep->s10_f2 / rep->s10_p[2];
        th[4] = rep->s10_f2;
    }
    for (i = nlaw; i < MFT_CAL_MAX_PARAMS; ++i) th[i] = 0.0;
    {
        int use0[MFT_CAL_P_COUNT];
        for (p = 0; p < MFT_CAL_P_COUNT; ++p) use0[p] = 0;
        mft__cal_layout(F, use0);
    }
    memset(&st, 0, sizeof st);
    rc = mft__cal_stage_fit(&R, F, th, &st, cov, &info, 0.0);
    if (rc) {
        snprintf(rep->message, sizeof rep->message, "baseline fit failed: %s", mft_result_string(rc));
        MFT_FREE(mem, opt.alloc_ctx);
        return rc;
    }
    st.effect = -1;
    st.z = 0.0;
    rep->stage[0] = st;
    rep->nstage = 1;
    rep->rms_before = st.rms;
    rep->rms_before_sd = st.rms_sd;
    rep->np_before_ = F->np;
    memcpy(rep->theta_before_, th, sizeof(double) * (size_t)F->np);
    mft__cal_fill_params(rep, d, F, th, cov);
    rep->rank = info.rank;
    rep->cond = info.cond;
    rep->indistinct[0] = '\0';
    /* the loop */
    for (round = 0; round < opt.max_rounds; ++round) {
        mft_cal_stage cur = rep->stage[rep->nstage - 1], cst[MFT_CAL_EFFECT_COUNT];
        double score[MFT_CAL_EFFECT_COUNT], cth[MFT_CAL_EFFECT_COUNT][MFT_CAL_MAX_PARAMS], best_rms = HUGE_VAL;
        static const int ncv = MFT_CAL_MAX_PARAMS * MFT_CAL_MAX_PARAMS;
        double ccov[MFT_CAL_MAX_PARAMS * MFT_CAL_MAX_PARAMS], ccovs[MFT_CAL_EFFECT_COUNT][MFT_CAL_MAX_PARAMS * MFT_CAL_MAX_PARAMS];
        mft__cal_fit cf[MFT_CAL_EFFECT_COUNT];
        mft_cal_lsq_info cinfo[MFT_CAL_EFFECT_COUNT];
        int order[MFT_CAL_EFFECT_COUNT], no = 0, k, best = -1, ok[MFT_CAL_EFFECT_COUNT];
        double rob_cur = 0.0;
        if (cur.rms <= 1.1 * R.noise_ref) break; /* nothing left above the noise */
        mft__cal_select(F, 0);
        F->delta = 3.0 * (R.noise_ref > 0.0 ? R.noise_ref : 1e-3);
        if (mft__cal_resid(F, th, -1, R.rb) == MFT_OK) rob_cur = mft__cal_dot(R.rb, R.rb, F->m);
        F->delta = 0.0;
        for (e = 0; e < MFT_CAL_EFFECT_COUNT; ++e) {
            ok[e] = 0;
            score[e] = -1.0;
            if (!rep->applicable[e] || F->use[mft__cal_eff_param[e]]) continue;
            score[e] = mft__cal_score(&R, F, th, e);
            order[no++] = e;
        }
        for (i = 1; i < no; ++i) {
            int x = order[i];
            for (k = i - 1; k >= 0 && score[order[k]] < score[x]; --k) order[k + 1] = order[k];
            order[k + 1] = x;
        }
        if (round == 0) for (e = 0; e < MFT_CAL_EFFECT_COUNT; ++e) rep->score[e] = score[e];
        for (k = 0; k < no && k < opt.screen; ++k) {
            int use[MFT_CAL_P_COUNT], pe, starts, s;
            double bestrss = HUGE_VAL, tstart[MFT_CAL_MAX_PARAMS];
            e = order[k];
            pe = mft__cal_eff_param[e];
            for (p = 0; p < MFT_CAL_P_COUNT; ++p) use[p] = F->use[p];
            use[pe] = 1;
            if (e == MFT_CAL_CREEP) use[MFT_CAL_P_CREEP_TAU] = 1;
            cf[e] = *F;
            mft__cal_layout(&cf[e], use);
            /* several starts where the effect moves the snaps (RSS is then
             * piecewise constant in it) or enters through a time constant */
            starts = e == MFT_CAL_CREEP ? 2 : ((e == MFT_CAL_GRAVITY || e == MFT_CAL_FRICTION) ? 3 : 1);
            for (s = 0; s < starts; ++s) {
                double init[MFT_CAL_P_COUNT];
                mft_cal_stage cs;
                mft_cal_lsq_info ci;
                memcpy(init, R.nom, sizeof init);
                if (e == MFT_CAL_CREEP) init[MFT_CAL_P_CREEP_TAU] = log((s == 0 ? 3.0 : 30.0) * dtm);
                if (e == MFT_CAL_GRAVITY || e == MFT_CAL_FRICTION) init[pe] *= s == 0 ? 1.0 : (s == 1 ? 4.0 : 16.0);
                mft__cal_map(F, th, &cf[e], tstart, init);
                memset(&cs, 0, sizeof cs);
                if (mft__cal_stage_fit(&R, &cf[e], tstart, &cs, ccov, &ci, 0.99 * rob_cur) != MFT_OK) continue;
                if (cs.rss_train < bestrss) {
                    cinfo[e] = ci;
                    memcpy(ccovs[e], ccov, sizeof(double) * (size_t)ncv);
                    int q = cf[e].pidx[pe];
                    bestrss = cs.rss_train;
                    cst[e] = cs;
                    cst[e].effect = e;
                    cst[e].z = ccov[q * cf[e].np + q] > 0.0 ? fabs(tstart[q]) / sqrt(ccov[q * cf[e].np + q]) : 0.0;
                    memcpy(cth[e], tstart, sizeof(double) * (size_t)cf[e].np);
                    ok[e] = 1;
                }
            }
            if (!ok[e]) continue;
            tried[e] = 1;
            if (round == 0) rep->tried_rms[e] = cst[e].rms;
            if (cst[e].rms < best_rms && cst[e].z > 3.0 && cst[e].bic < cur.bic &&
                cst[e].rms < (1.0 - opt.min_gain) * cur.rms) {
                best_rms = cst[e].rms;
                best = e;
            }
        }
        if (best < 0) break;
        /* effects that do as well cannot be told apart with these data */
        for (k = 0; k < no && k < opt.screen; ++k) {
            e = order[k];
            if (e == best || !ok[e]) continue;
            if (cst[e].z > 3.0 && cst[e].bic < cur.bic && cst[e].rms <= 1.05 * best_rms) {
                size_t L = strlen(rep->indistinct);
                snprintf(rep->indistinct + L, sizeof rep->indistinct - L,
                         "%s%s and %s fit equally well (held-out RMS %.4g vs %.4g mm); to separate them: %s.",
                         L ? " " : "", mft__cal_effect_names[best], mft__cal_effect_names[e], best_rms,
                         cst[e].rms, mft__cal_separate(best, e));
            }
        }
        {
            int ns = cf[best].np;
            *F = cf[best];
            memcpy(th, cth[best], sizeof(double) * (size_t)ns);
            memcpy(cov, ccovs[best], sizeof(double) * (size_t)ncv);
            rep->rank = cinfo[best].rank;
            rep->cond = cinfo[best].cond;
        }
        rep->stage[rep->nstage++] = cst[best];
        rep->effects_added[rep->n_added++] = best;
    }
    (void)tried;
    {
        mft_cal_stage fin = rep->stage[rep->nstage - 1];
        double ratio = R.noise_ref > 0.0 ? fin.rms / R.noise_ref : HUGE_VAL;
        size_t L;
        char names[200];
        names[0] = '\0';
        for (i = 0; i < rep->n_added; ++i) {
            L = strlen(names);
            snprintf(names + L, sizeof names - L, "%s%s", i ? ", " : "", mft__cal_effect_names[rep->effects_added[i]]);
        }
        rep->rms_after = fin.rms;
        rep->rms_after_sd = fin.rms_sd;
        rep->np_after_ = F->np;
        memcpy(rep->theta_after_, th, sizeof(double) * (size_t)F->np);
        for (p = 0; p < MFT_CAL_P_COUNT; ++p) { rep->use_after_[p] = F->use[p]; rep->use_before_[p] = 0; }
        mft__cal_fill_params(rep, d, F, th, cov);
        const char *what = rep->ntest > 0 ? "held-out" : "in-sample";
        rep->unexplained = ratio > 1.5;
        if (!rep->unexplained)
            snprintf(rep->verdict, sizeof rep->verdict,
                     "%s%s: %s RMS %.3g mm = %.2f x noise floor %.3g mm; residual whiteness p = %.2g",
                     rep->n_added ? "explained after adding " : "no effect needed", names, what, fin.rms, ratio,
                     R.noise_ref, fin.white_p);
        else
            snprintf(rep->verdict, sizeof rep->verdict,
                     "unexplained%s%s%s: %s RMS %.3g mm = %.2f x noise floor %.3g mm remains structured "
                     "(whiteness p = %.2g) and no candidate effect explains it",
                     rep->n_added ? " (partly explained by " : "", rep->n_added ? names : "",
                     rep->n_added ? ")" : "", what, fin.rms, ratio,
                     R.noise_ref, fin.white_p);
        if (rep->indistinct[0]) {
            L = strlen(rep->verdict);
            snprintf(rep->verdict + L, sizeof rep->verdict - L,
                     "; the attribution is ambiguous: another effect fits as well (see indistinguishable)");
        }
    }
    MFT_FREE(mem, opt.alloc_ctx);
    return MFT_OK;
}

MFT__DEF int mft_cal_predict(const mft_cal_data *d, const mft_cal_report *rep,
                             const mft_cal_options *opt, int which, double *u, int *is_heldout)
{
    mft__cal_fit F;
    int by_spec, tr, *iset, *row0, maxlen = 0, use0[MFT_CAL_P_COUNT], p, rc = MFT_OK;
    double *tmp;
    mft_cal_options o = opt ? *opt : mft_cal_options_default();
    if (!d || !rep || !u || !rep->nlaw_) return MFT_ERR_ARG;
    for (tr = 0; tr < d->ntrial; ++tr)
        if (d->trial_start[tr + 1] - d->trial_start[tr] > maxlen) maxlen = d->trial_start[tr + 1] - d->trial_start[tr];
    tmp = (double *)MFT_MALLOC(sizeof(double) * ((size_t)maxlen + (size_t)d->ntrial + 2), o.alloc_ctx);
    if (!tmp) return MFT_ERR_NOMEM;
    iset = (int *)(tmp + maxlen);
    row0 = iset + d->ntrial;
    mft__cal_setup(d, &F, rep->nlaw_, iset, row0, u, tmp, &o, &by_spec);
    for (p = 0; p < MFT_CAL_P_COUNT; ++p) use0[p] = which ? rep->use_after_[p] : 0;
    mft__cal_layout(&F, use0);
    for (tr = 0; tr < d->ntrial && rc == MFT_OK; ++tr) {
        int a = d->trial_start[tr], i;
        rc = mft__cal_sim_trial(&F, which ? rep->theta_after_ : rep->theta_before_, tr, u + a);
        if (is_heldout)
            for (i = a; i < d->trial_start[tr + 1]; ++i) is_heldout[i] = iset[tr];
    }
    MFT_FREE(tmp, o.alloc_ctx);
    return rc;
}

/* ---- >>calibration-report ----------------------------------------------- */
typedef struct mft__cal_sb { char *buf; size_t cap, len; } mft__cal_sb;

#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
static void mft__cal_put(mft__cal_sb *sb, const char *fmt, ...)
{
    va_list ap;
    int n;
    char *dst = (sb->buf && sb->len < sb->cap) ? sb->buf + sb->len : NULL;
    size_t room = dst ? sb->cap - sb->len : 0;
    va_start(ap, fmt);
    n = vsnprintf(dst, room, fmt, ap);
    va_end(ap);
    if (n > 0) sb->len += (size_t)n;
}

static void mft__cal_put_str(mft__cal_sb *sb, const char *s)
{
    mft__cal_put(sb, "\"");
    for (; *s; ++s) {
        if (*s == '"' || *s == '\\') mft__cal_put(sb, "\\%c", *s);
        else if ((unsigned char)*s < 32) mft__cal_put(sb, " ");
        else mft__cal_put(sb, "%c", *s);
    }
    mft__cal_put(sb, "\"");
}

static void mft__cal_put_num(mft__cal_sb *sb, double v)
{
    if (mft__finite(v) && fabs(v) < 1e299) mft__cal_put(sb, "%.6g", v);
    else mft__cal_put(sb, "null");
}

MFT__DEF size_t mft_cal_report_text(const mft_cal_report *rep, const mft_cal_data *d, char *buf, size_t cap)
{
    static const char *const s10n[5] = {"k1 [N/mm^2]", "k2 [N/mm^2]", "k3 [N/mm^2]", "l1 [mm]", "l2 [mm]"};
    mft__cal_sb sb;
    int i, e;
    sb.buf = buf; sb.cap = cap; sb.len = 0;
    if (buf && cap) buf[0] = '\0';
    if (!rep) return 0;
    mft__cal_put(&sb, "== mft calibration report ==\n");
    if (d) {
        mft__cal_put(&sb, "data: %d samples, %d trials, %d specimens, %s, folds %d, R %g mm, gravity %s\n",
                     d->n, d->ntrial, d->nspec, d->structure ? "mft" : "cft", d->folds, d->R,
                     d->gravity == 1 ? "free_end_down" : d->gravity == 2 ? "free_end_up" : d->gravity == 3 ? "horizontal" : "none");
        for (i = 0; i < d->nignored && i < MFT_CAL_MAX_IGNORED; ++i)
            mft__cal_put(&sb, "ignored: %s\n", d->ignored[i]);
        if (d->nignored > MFT_CAL_MAX_IGNORED)
            mft__cal_put(&sb, "ignored: ... %d more\n", d->nignored - MFT_CAL_MAX_IGNORED);
    }
    if (rep->message[0]) mft__cal_put(&sb, "error: %s\n", rep->message);
    if (rep->s10_ok) {
        mft__cal_put(&sb, "\nS10 calibration (%s law, median over %d %s, bootstrap SD):\n",
                     rep->s10_trilinear ? "trilinear" : "linear", rep->s10_units,
                     d && d->nspec >= 3 ? "specimens" : "trials");
        for (i = 0; i < (rep->s10_trilinear ? 5 : 1); ++i) {
            if (rep->s10_sd[i] >= 0.0)
                mft__cal_put(&sb, "  %-12s %9.4f +- %.4f\n", s10n[i], rep->s10_p[i], rep->s10_sd[i]);
            else
                mft__cal_put(&sb, "  %-12s %9.4f (no uncertainty: fewer than 3 units)\n", s10n[i], rep->s10_p[i]);
        }
        if (rep->s10_trilinear)
            mft__cal_put(&sb, "  instability forces per length f1 = %.4f, f2 = %.4f N/mm; covariance rank %d/5; "
                              "open-branch LSQ condition %.3g\n",
                         rep->s10_f1, rep->s10_f2, rep->s10_rank, rep->s10_cond);
        if (rep->s10_f2_bound)
            mft__cal_put(&sb, "  note: some trials never snapped closed; f2 there is an upper bound only\n");
    }
    if (!rep->nstage) return sb.len;
    if (rep->ntest > 0)
        mft__cal_put(&sb, "\nresidual loop: %d training / %d held-out samples (%s held out)\n", rep->ntrain,
                     rep->ntest, rep->holdout_specimens ? "whole specimens" : "whole trials");
    else
        mft__cal_put(&sb, "\nresidual loop: %d samples, one trial only: nothing can be held out, "
                          "every RMS below is in-sample (record more trials)\n", rep->ntrain);
    mft__cal_put(&sb, "noise floor: %.4g mm estimated (lag-1 correlation %.2f)", rep->noise_floor, rep->noise_rho);
    if (rep->noise_declared >= 0.0) mft__cal_put(&sb, ", %.4g mm declared", rep->noise_declared);
    mft__cal_put(&sb, "; effective sample size %.2f x N\n", rep->n_eff_ratio);
    mft__cal_put(&sb, "candidate signatures (share of the baseline training residual, first order):\n");
    for (e = 0; e < MFT_CAL_EFFECT_COUNT; ++e) {
        if (!rep->applicable[e]) { mft__cal_put(&sb, "  %-14s not applicable to these data\n", mft_cal_effect_name(e)); continue; }
        mft__cal_put(&sb, "  %-14s score %.3f", mft_cal_effect_name(e), rep->score[e]);
        if (rep->tried_rms[e] >= 0.0) mft__cal_put(&sb, "   refitted: held-out RMS %.4g mm", rep->tried_rms[e]);
        mft__cal_put(&sb, "\n");
    }
    mft__cal_put(&sb, "stages (held-out RMS +- spread over trials):\n");
    for (i = 0; i < rep->nstage; ++i) {
        const mft_cal_stage *s = &rep->stage[i];
        mft__cal_put(&sb, "  %-16s RMS %.4g +- %.3g mm  BIC %.1f  whiteness p %.2g", i ? mft_cal_effect_name(s->effect) : "baseline",
                     s->rms, s->rms_sd, s->bic, s->white_p);
        if (i) mft__cal_put(&sb, "  |z| %.1f", s->z);
        mft__cal_put(&sb, "\n");
    }
    mft__cal_put(&sb, "effects added:");
    for (i = 0; i < rep->n_added; ++i) mft__cal_put(&sb, " %s", mft_cal_effect_name(rep->effects_added[i]));
    if (!rep->n_added) mft__cal_put(&sb, " none");
    mft__cal_put(&sb, "\nheld-out RMS before %.4g mm, after %.4g mm\n", rep->rms_before, rep->rms_after);
    mft__cal_put(&sb, "fitted parameters (SD from the covariance, scaled by s^2 and N/n_eff; rank %d, condition %.3g):\n",
                 rep->rank, rep->cond);
    for (i = 0; i < rep->np; ++i)
        mft__cal_put(&sb, "  %-18s %12.6g +- %.3g\n", rep->pname[i], rep->pval[i], rep->psd[i]);
    if (rep->law.nseg == 3)
        mft__cal_put(&sb, "  law: k = [%.4f, %.4f, %.4f] N/mm^2, breakpoints [%.4f, %.4f] mm\n", rep->law.k[0],
                     rep->law.k[1], rep->law.k[2], rep->law.brk[0], rep->law.brk[1]);
    if (rep->indistinct[0]) mft__cal_put(&sb, "indistinguishable: %s\n", rep->indistinct);
    mft__cal_put(&sb, "verdict: %s\n", rep->verdict);
    return sb.len;
}

MFT__DEF size_t mft_cal_report_json(const mft_cal_report *rep, char *buf, size_t cap)
{
    mft__cal_sb sb;
    int i, e;
    sb.buf = buf; sb.cap = cap; sb.len = 0;
    if (buf && cap) buf[0] = '\0';
    if (!rep) return 0;
    mft__cal_put(&sb, "{\n  \"effects_added\": [");
    for (i = 0; i < rep->n_added; ++i) {
        mft__cal_put(&sb, "%s", i ? ", " : "");
        mft__cal_put_str(&sb, mft_cal_effect_name(rep->effects_added[i]));
    }
    mft__cal_put(&sb, "],\n  \"rms_before\": "); mft__cal_put_num(&sb, rep->rms_before);
    mft__cal_put(&sb, ",\n  \"rms_before_sd\": "); mft__cal_put_num(&sb, rep->rms_before_sd);
    mft__cal_put(&sb, ",\n  \"rms_after\": "); mft__cal_put_num(&sb, rep->rms_after);
    mft__cal_put(&sb, ",\n  \"rms_after_sd\": "); mft__cal_put_num(&sb, rep->rms_after_sd);
    mft__cal_put(&sb, ",\n  \"noise_floor\": "); mft__cal_put_num(&sb, rep->noise_floor);
    mft__cal_put(&sb, ",\n  \"noise_declared\": ");
    if (rep->noise_declared >= 0.0) mft__cal_put_num(&sb, rep->noise_declared); else mft__cal_put(&sb, "null");
    mft__cal_put(&sb, ",\n  \"unexplained\": %s", rep->unexplained ? "true" : "false");
    mft__cal_put(&sb, ",\n  \"verdict\": "); mft__cal_put_str(&sb, rep->verdict);
    mft__cal_put(&sb, ",\n  \"indistinguishable\": "); mft__cal_put_str(&sb, rep->indistinct);
    mft__cal_put(&sb, ",\n  \"params\": {");
    for (i = 0; i < rep->np; ++i) {
        mft__cal_put(&sb, "%s\n    ", i ? "," : "");
        mft__cal_put_str(&sb, rep->pname[i]);
        mft__cal_put(&sb, ": {\"value\": "); mft__cal_put_num(&sb, rep->pval[i]);
        mft__cal_put(&sb, ", \"sd\": "); mft__cal_put_num(&sb, rep->psd[i]);
        mft__cal_put(&sb, "}");
    }
    mft__cal_put(&sb, "\n  },\n  \"law\": {\"k\": [");
    for (i = 0; i < rep->law.nseg; ++i) { mft__cal_put(&sb, "%s", i ? ", " : ""); mft__cal_put_num(&sb, rep->law.k[i]); }
    mft__cal_put(&sb, "], \"brk\": [");
    for (i = 0; i + 1 < rep->law.nseg; ++i) { mft__cal_put(&sb, "%s", i ? ", " : ""); mft__cal_put_num(&sb, rep->law.brk[i]); }
    mft__cal_put(&sb, "]},\n  \"s10\": {\"trilinear\": %s, \"units\": %d, \"names\": [\"k1\", \"k2\", \"k3\", \"l1\", \"l2\"], \"value\": [",
                 rep->s10_trilinear ? "true" : "false", rep->s10_units);
    for (i = 0; i < 5; ++i) { mft__cal_put(&sb, "%s", i ? ", " : ""); mft__cal_put_num(&sb, rep->s10_p[i]); }
    mft__cal_put(&sb, "], \"sd\": [");
    for (i = 0; i < 5; ++i) { mft__cal_put(&sb, "%s", i ? ", " : ""); mft__cal_put_num(&sb, rep->s10_sd[i] >= 0 ? rep->s10_sd[i] : HUGE_VAL); }
    mft__cal_put(&sb, "], \"rank\": %d},\n  \"stages\": [", rep->s10_rank);
    for (i = 0; i < rep->nstage; ++i) {
        const mft_cal_stage *s = &rep->stage[i];
        mft__cal_put(&sb, "%s\n    {\"effect\": ", i ? "," : "");
        mft__cal_put_str(&sb, i ? mft_cal_effect_name(s->effect) : "baseline");
        mft__cal_put(&sb, ", \"rms\": "); mft__cal_put_num(&sb, s->rms);
        mft__cal_put(&sb, ", \"rms_sd\": "); mft__cal_put_num(&sb, s->rms_sd);
        mft__cal_put(&sb, ", \"bic\": "); mft__cal_put_num(&sb, s->bic);
        mft__cal_put(&sb, ", \"z\": "); mft__cal_put_num(&sb, s->z);
        mft__cal_put(&sb, ", \"whiteness_p\": "); mft__cal_put_num(&sb, s->white_p);
        mft__cal_put(&sb, "}");
    }
    mft__cal_put(&sb, "\n  ],\n  \"scores\": {");
    for (e = 0; e < MFT_CAL_EFFECT_COUNT; ++e) {
        mft__cal_put(&sb, "%s", e ? ", " : "");
        mft__cal_put_str(&sb, mft_cal_effect_name(e));
        mft__cal_put(&sb, ": ");
        if (rep->applicable[e]) mft__cal_put_num(&sb, rep->score[e]); else mft__cal_put(&sb, "null");
    }
    mft__cal_put(&sb, "}\n}\n");
    return sb.len;
}
/* >>calibration-impl-end */

#endif /* MFT__IMPLEMENTATION_DONE */
#endif /* MFT_IMPLEMENTATION */

/*
------------------------------------------------------------------------------
LICENSE: MIT. Copyright (c) 2026 the mft.h authors.
Permission is hereby granted, free of charge, to any person obtaining a copy of
this software and associated documentation files (the "Software"), to deal in
the Software without restriction, including without limitation the rights to
use, copy, modify, merge, publish, distribute, sublicense, and/or sell copies
of the Software, and to permit persons to whom the Software is furnished to do
so, subject to the following conditions: The above copyright notice and this
permission notice shall be included in all copies or substantial portions of
the Software. THE SOFTWARE IS PROVIDED "AS IS", WITHOUT WARRANTY OF ANY KIND.
------------------------------------------------------------------------------
*/
