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
 * ==================================================================== */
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
