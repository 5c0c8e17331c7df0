/* gen_data.h - simulated Circular Folded Tube experiments for the
 * calibration loop of mft.h: the generator as a library (the CLI is
 * examples/gen_data.c; tests and examples include this header after
 * mft.h's declarations). Two generators:
 *
 *  - gen_make / gen_make_mft (gen_config): the fixed protocol the loop was
 *    first built on (force steps up through both snaps and back, three
 *    dwell times, small reversals, one force scale per specimen), kept for
 *    the tests written against it;
 *  - gen_draw + gen_run (gen_family, gen_protocol, gen_dataset): every
 *    choice of the protocol drawn from a seed over the whole family of
 *    tests, force or displacement control, with writers for the library's
 *    CSV (gen_write_csv), a machine export (gen_write_export) and the
 *    hidden truth (gen_write_truth). The family and the numerics are in
 *    docs/GENERATOR.md.
 *
 * Everything here is static; unused functions do not warn.
 */
#ifndef GEN_DATA_H
#define GEN_DATA_H
#include "mft.h"
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#if defined(__GNUC__) || defined(__clang__)
#define GEN_UNUSED __attribute__((unused))
#else
#define GEN_UNUSED
#endif

typedef struct gen_config {
    int specimens, trials, folds;
    double R;
    double noise_sd, noise_phi;   /* AR(1) noise: marginal SD [mm], lag-1 coefficient */
    double scatter;               /* SD of ln(force scale) over specimens          */
    const char *effect;           /* see above                                    */
    double amp;                   /* effect magnitude, 0 -> default               */
    double tau;                   /* creep time [s] / periodic period [s], 0 -> default */
    double dF;                    /* force step [N]                               */
    double Fmax, Fmin;            /* [N]                                          */
    double dwell0;                /* dwell of the fastest trial [s], x4 per trial  */
    int samples_per_step;
    int gravity;                  /* orientation written to the file (mft_cal_gravity) */
    int declare_noise;            /* write "# noise_sd:" too                      */
    int substeps;                 /* generator substeps per sample interval       */
    int structure;                /* 0 cft, 1 mft                                 */
    int modules;                  /* MFT: number of modules                       */
    double l, beta_deg;           /* MFT: module length [mm], helix angle [deg]   */
    double mft_dF;                /* MFT: force increment per core solve [N]      */
    unsigned long long seed;
} gen_config;

GEN_UNUSED static gen_config gen_default(void)
{
    gen_config c;
    memset(&c, 0, sizeof c);
    c.specimens = 4;
    c.trials = 3;
    c.folds = 3;
    c.R = 2.0;
    c.noise_sd = 0.01;
    c.noise_phi = 0.6;
    c.scatter = 0.03;
    c.effect = "none";
    c.dF = 0.06;
    c.Fmax = 2.8;
    c.Fmin = -1.2;
    c.dwell0 = 0.6;
    c.samples_per_step = 3;
    c.gravity = MFT_CAL_GRAVITY_FREE_END_DOWN;
    c.substeps = 64;
    c.seed = 1;
    c.modules = 3;
    c.l = 3.6;
    c.beta_deg = 60.0;
    c.mft_dF = 0.005;
    return c;
}

GEN_UNUSED static const char *const gen_effect_names[] = {"damping", "friction", "gravity", "rest_offset",
                                                "compliance", "creep", "sensor_offset", "none",
                                                "stiffening", "periodic"};
GEN_UNUSED static const double gen_effect_default[] = {3.0, 0.3, 0.1, 0.06, 0.15, 0.3, 0.15, 0.0, 1.5, 0.05};

GEN_UNUSED static int gen_effect_index(const char *name)
{
    int i;
    for (i = 0; i < 10; ++i)
        if (strcmp(name, gen_effect_names[i]) == 0) return i;
    return -1;
}

/* ---- a growing string ---- */
typedef struct gen_str { char *s; size_t len, cap; } gen_str;
GEN_UNUSED static void gen_put(gen_str *b, const char *fmt, ...)
{
    va_list ap;
    int n;
    for (;;) {
        size_t room = b->cap - b->len;
        va_start(ap, fmt);
        n = vsnprintf(b->s ? b->s + b->len : NULL, b->s ? room : 0, fmt, ap);
        va_end(ap);
        if (n < 0) return;
        if (b->s && (size_t)n < room) { b->len += (size_t)n; return; }
        {
            size_t nc = b->cap * 2 + (size_t)n + 4096;
            char *ns = (char *)realloc(b->s, nc);
            if (!ns) return;
            b->s = ns;
            b->cap = nc;
        }
    }
}

/* ---- random numbers (xorshift64*) ---- */
GEN_UNUSED static double gen_uniform(unsigned long long *s)
{
    *s ^= *s >> 12; *s ^= *s << 25; *s ^= *s >> 27;
    return ((double)((*s * 2685821657736338717ULL) >> 11) + 0.5) / 9007199254740992.0;
}
GEN_UNUSED static double gen_normal(unsigned long long *s)
{
    double a = gen_uniform(s), b = gen_uniform(s);
    return sqrt(-2.0 * log(a)) * cos(2.0 * 3.14159265358979323846 * b);
}

/* fold force [N] and its slope: S f(x) (+ stiffening S kq max(0, x - l2)^2) */
GEN_UNUSED static double gen_force(const mft_law *law, double S, double kq, double x, double *slope)
{
    double f = S * mft_law_force(law, x), k = S * mft_law_stiffness(law, x);
    if (kq > 0.0 && law->nseg == 3 && x > law->brk[1]) {
        double e = x - law->brk[1];
        f += S * kq * e * e;
        k += 2.0 * S * kq * e;
    }
    if (slope) *slope = k;
    return f;
}

/* root of g(w) = gen_force(w - w0) + A (w - wn) + B = 0, g increasing */
GEN_UNUSED static double gen_root(const mft_law *law, double S, double kq, double w0, double A, double wn, double B)
{
    double lo = wn, hi = wn, step = 1e-3, w, gl, gh, k;
    double g0 = gen_force(law, S, kq, wn - w0, NULL) + B;
    if (g0 == 0.0) return wn;
    if (g0 < 0.0) {
        for (;;) { hi = lo + step; gh = gen_force(law, S, kq, hi - w0, NULL) + A * (hi - wn) + B; if (gh > 0) break; lo = hi; step *= 2.0; }
    } else {
        for (;;) { lo = hi - step; gl = gen_force(law, S, kq, lo - w0, NULL) + A * (lo - wn) + B; if (gl < 0) break; hi = lo; step *= 2.0; }
    }
    w = 0.5 * (lo + hi);
    for (;;) {
        double g = gen_force(law, S, kq, w - w0, &k) + A * (w - wn) + B, wn2;
        if (g > 0) hi = w; else lo = w;
        k += A;
        wn2 = k > 0 ? w - g / k : 0.5 * (lo + hi);
        if (!(wn2 > lo && wn2 < hi)) wn2 = 0.5 * (lo + hi);
        if (fabs(wn2 - w) < 1e-14 || hi - lo < 1e-14) return wn2;
        w = wn2;
    }
}

/* force levels of one trial, in steps of dF: up with a small reversal,
 * down through the contraction snap with a small reversal, back to 0 */
GEN_UNUSED static int gen_levels(const gen_config *c, double *lv, int cap)
{
    int n = 0, kmax = (int)floor(c->Fmax / c->dF + 0.5), kmin = (int)floor(c->Fmin / c->dF - 0.5) + 1,
        krev1 = (int)(0.45 * kmax), krev2 = (int)(0.35 * kmax), k, j;
#define GEN_PUSH(v) do { if (n < cap) lv[n++] = (v) * c->dF; } while (0)
    for (k = 0; k <= kmax; ++k) {
        GEN_PUSH(k);
        if (k == krev1) { for (j = 1; j <= 3; ++j) GEN_PUSH(k - j); for (j = 2; j >= 0; --j) GEN_PUSH(k - j); }
    }
    for (k = kmax - 1; k >= kmin; --k) {
        GEN_PUSH(k);
        if (k == krev2) { for (j = 1; j <= 3; ++j) GEN_PUSH(k + j); for (j = 2; j >= 0; --j) GEN_PUSH(k + j); }
    }
    for (k = kmin + 1; k <= 0; ++k) GEN_PUSH(k);
#undef GEN_PUSH
    return n;
}

/* Generate: csv gets the data file, truth the hidden truth (both malloc'd). */
GEN_UNUSED static int gen_make(const gen_config *c, char **csv, char **truth)
{
    gen_str out = {NULL, 0, 0}, tr = {NULL, 0, 0};
    mft_law law;
    int eff = gen_effect_index(c->effect), sp, t, i, j, s, nlev;
    double amp, par, lv[2048], Lc = 2.0 * 3.14159265358979323846 * c->R, kmin = 0.0;
    double cdamp = 0, Ff = 0, W = 0, w0 = 0, C = 0, kv = 0, tau = 1, d0 = 0, kq = 0, pa = 0, pper = 1, gs;
    unsigned long long rng = c->seed * 0x9E3779B97F4A7C15ULL + 7;
    static const char *const gname[4] = {"none", "free_end_down", "free_end_up", "horizontal"};
    if (eff < 0 || c->folds < 1 || c->folds > MFT_CAL_MAX_FOLDS) return -1;
    mft_law_table_s1_circ(&law);
    for (j = 0; j < law.nseg; ++j) if (law.k[j] < kmin) kmin = law.k[j];
    amp = c->amp != 0.0 ? c->amp : gen_effect_default[eff];
    par = c->tau > 0.0 ? c->tau : (eff == 9 ? 7.0 : 4.0);
    gs = c->gravity == MFT_CAL_GRAVITY_FREE_END_DOWN ? 1.0 : c->gravity == MFT_CAL_GRAVITY_FREE_END_UP ? -1.0 : 0.0;
    switch (eff) {
    case 0: cdamp = amp; break;
    case 1: Ff = amp; break;
    case 2: W = amp; break;
    case 3: w0 = amp; break;
    case 4: C = amp; break;
    case 5: kv = amp; tau = par; break;
    case 6: d0 = amp; break;
    case 8: kq = amp; break;
    case 9: pa = amp; pper = par; break;
    default: break;
    }
    nlev = gen_levels(c, lv, 2048);
    gen_put(&out, "# structure: cft\n# folds: %d\n# R: %g\n# control: force\n# gravity: %s\n", c->folds, c->R,
            gname[c->gravity & 3]);
    if (c->declare_noise) gen_put(&out, "# noise_sd: %g\n", c->noise_sd);
    gen_put(&out, "# generator: gen_data, effect not declared\n");
    gen_put(&out, "trial,specimen,t,F,u\n");
    gen_put(&tr, "effect: %s\namplitude: %g\nparameter2: %g\nnoise_sd: %g\nnoise_phi: %g\nscatter: %g\n",
            c->effect, amp, par, c->noise_sd, c->noise_phi, c->scatter);
    gen_put(&tr, "law_k: %g %g %g\nlaw_brk: %g %g\n", law.k[0], law.k[1], law.k[2], law.brk[0], law.brk[1]);
    for (sp = 0; sp < c->specimens; ++sp) {
        double a = exp(c->scatter * gen_normal(&rng)), S = Lc * a;
        gen_put(&tr, "specimen %d force_scale: %.6f\n", sp + 1, a);
        for (t = 0; t < c->trials; ++t) {
            double w[MFT_CAL_MAX_FOLDS], Q[MFT_CAL_MAX_FOLDS], dwell = c->dwell0 * pow(4.0, t), time = 0.0,
                   e = c->noise_sd * gen_normal(&rng), hint = dwell / c->samples_per_step;
            int id = sp * c->trials + t + 1;
            for (j = 0; j < c->folds; ++j) w[j] = w0 > 0.0 ? w0 : 0.0, Q[j] = 0.0;
            for (i = 0; i < nlev; ++i) {
                int k;
                for (k = 0; k < c->samples_per_step; ++k) {
                    double dt = hint / c->substeps, u = 0.0, F = lv[i];
                    for (s = 0; s < c->substeps; ++s) {
                        time += dt;
                        for (j = 0; j < c->folds; ++j) {
                            double Fi = F + gs * W * (double)(c->folds - j), wn = w[j], ex = exp(-dt / tau);
                            double Ac = kv > 0.0 ? S * kv * tau / dt * (1.0 - ex) : 0.0;
                            double Bq = kv > 0.0 ? Q[j] * ex : 0.0;
                            double A = cdamp / dt + Ac, Amin = 1.5 * S * (-kmin), g0, wnew;
                            if (A < Amin) A = Amin; /* numerical viscosity: monotone step */
                            g0 = gen_force(&law, S, kq, wn - w0, NULL) + Bq - Fi;
                            if (g0 < -Ff) wnew = gen_root(&law, S, kq, w0, A, wn, Bq - Fi + Ff);
                            else if (g0 > Ff) wnew = gen_root(&law, S, kq, w0, A, wn, Bq - Fi - Ff);
                            else wnew = wn;
                            if (wnew < 0.0) wnew = 0.0;
                            if (kv > 0.0) Q[j] = Bq + Ac * (wnew - wn);
                            w[j] = wnew;
                        }
                    }
                    for (j = 0; j < c->folds; ++j) u += w[j];
                    u += C * F + d0 + pa * sin(2.0 * 3.14159265358979323846 * time / pper);
                    e = c->noise_phi * e + sqrt(1.0 - c->noise_phi * c->noise_phi) * c->noise_sd * gen_normal(&rng);
                    gen_put(&out, "%d,%d,%.6f,%.5f,%.6f\n", id, sp + 1, time, F, u + e);
                }
            }
        }
    }
    *csv = out.s;
    *truth = tr.s;
    return 0;
}

/* MFT experiments: the quasi-static MFT of mft.h (Table S1 laws, specimen
 * force scale), stepped along the force history in increments of mft_dF
 * (0.005 N; the fit uses 0.02 N) with a Newton tolerance of 1e-11 (the fit:
 * 1e-9); hidden effects: none, compliance, sensor_offset, periodic. One force
 * level is held for samples_per_step samples (quasi-static: only the noise
 * changes). Columns trial, specimen, t, F, u, ur, theta. */
GEN_UNUSED static int gen_make_mft(const gen_config *c, char **csv, char **truth)
{
    gen_str out = {NULL, 0, 0}, tr = {NULL, 0, 0};
    int eff = gen_effect_index(c->effect), sp, t, i, k, nlev, n, rc;
    double amp, par, lv[2048], C = 0, d0 = 0, pa = 0, pper = 1, *F, *u, *ur, *th;
    unsigned long long rng = c->seed * 0x9E3779B97F4A7C15ULL + 11;
    mft_cal_mft_model m;
    if (eff != 4 && eff != 6 && eff != 7 && eff != 9) return -1;
    amp = c->amp != 0.0 ? c->amp : gen_effect_default[eff];
    par = c->tau > 0.0 ? c->tau : 7.0;
    if (eff == 4) C = amp;
    if (eff == 6) d0 = amp;
    if (eff == 9) { pa = amp; pper = par; }
    memset(&m, 0, sizeof m);
    m.n_modules = c->modules;
    m.R = c->R;
    m.l = c->l;
    m.beta_deg = c->beta_deg;
    mft_law_table_s1_circ(&m.circ);
    mft_law_table_s1_helic(&m.helic);
    m.max_dF = c->mft_dF;
    m.tol_res = 1e-9;
    nlev = gen_levels(c, lv, 2048);
    n = nlev * c->samples_per_step;
    F = (double *)malloc(sizeof(double) * (size_t)n * 4);
    if (!F) return -1;
    u = F + n; ur = u + n; th = ur + n;
    for (i = 0; i < nlev; ++i)
        for (k = 0; k < c->samples_per_step; ++k) F[i * c->samples_per_step + k] = lv[i];
    gen_put(&out, "# structure: mft\n# modules: %d\n# R: %g\n# l: %g\n# beta_deg: %g\n# control: force\n# gravity: none\n",
            c->modules, c->R, c->l, c->beta_deg);
    if (c->declare_noise) gen_put(&out, "# noise_sd: %g\n", c->noise_sd);
    gen_put(&out, "# generator: gen_data, effect not declared\n");
    gen_put(&out, "trial,specimen,t,F,u,ur,theta\n");
    gen_put(&tr, "structure: mft\neffect: %s\namplitude: %g\nparameter2: %g\nnoise_sd: %g\nnoise_phi: %g\nscatter: %g\n",
            c->effect, amp, par, c->noise_sd, c->noise_phi, c->scatter);
    gen_put(&tr, "circ_k: %g %g %g\ncirc_brk: %g %g\nhelic_k: %g\nmft_dF: %g\n", m.circ.k[0], m.circ.k[1], m.circ.k[2],
            m.circ.brk[0], m.circ.brk[1], m.helic.k[0], m.max_dF);
    for (sp = 0; sp < c->specimens; ++sp) {
        m.force_scale = exp(c->scatter * gen_normal(&rng));
        gen_put(&tr, "specimen %d force_scale: %.6f\n", sp + 1, m.force_scale);
        rc = mft_cal_mft_simulate(&m, n, F, u, ur, th, NULL);
        if (rc) { free(F); free(out.s); free(tr.s); return rc; }
        for (t = 0; t < c->trials; ++t) {
            double dwell = c->dwell0 * pow(4.0, t), hint = dwell / c->samples_per_step, time = 0.0;
            double e = c->noise_sd * gen_normal(&rng);
            int id = sp * c->trials + t + 1;
            for (i = 0; i < n; ++i) {
                time += hint;
                e = c->noise_phi * e + sqrt(1.0 - c->noise_phi * c->noise_phi) * c->noise_sd * gen_normal(&rng);
                gen_put(&out, "%d,%d,%.6f,%.5f,%.6f,%.6f,%.6f\n", id, sp + 1, time, F[i],
                        u[i] + C * F[i] + d0 + pa * sin(2.0 * 3.14159265358979323846 * time / pper) + e, ur[i], th[i]);
            }
        }
    }
    free(F);
    *csv = out.s;
    *truth = tr.s;
    return 0;
}

/* ======================================================================
 * The protocol family (gen_draw, gen_run): see docs/GENERATOR.md.
 *
 * A seed draws everything a test lab would choose or could not control:
 * control mode, fold count, radius, the nominal law, specimens and trials
 * per specimen, each trial's kind (extension from closed, contraction from
 * open under a negative force, full cycle), where it stops (before the
 * instability, a few samples after it, or through it), continuous or
 * stepwise ramps at several rates, holds, small reversals, the sampling
 * rate, specimen scatter in each law parameter, the noise level and its
 * AR(1) colour, and the size of the hidden effect. The simulation is an
 * implicit gradient flow of the fold chain written here (its own law
 * evaluation, its own monotone root solves, exact exponential creep
 * update, Coulomb friction as a stick/slip test), not the library's
 * forward model.
 * ==================================================================== */
#define GEN_MAX_FOLDS 8
#define GEN_MAX_SPEC  12
#define GEN_MAX_TPS   6
#define GEN_MAX_TRIAL (GEN_MAX_SPEC * GEN_MAX_TPS)
#define GEN_MAX_WP    48


/* hidden effects: the seven library candidates (same order and names as
 * mft_cal_effect_name), clean, and effects outside the library's list */
enum {
    GEN_FX_DAMPING, GEN_FX_FRICTION, GEN_FX_GRAVITY, GEN_FX_REST_OFFSET, GEN_FX_COMPLIANCE,
    GEN_FX_CREEP, GEN_FX_SENSOR_OFFSET, GEN_FX_NONE, GEN_FX_DRIFT, GEN_FX_TEMPERATURE,
    GEN_FX_STIFFENING, GEN_FX_COUNT
};
GEN_UNUSED static const char *const gen_fx_names[GEN_FX_COUNT] = {
    "damping", "friction", "gravity", "rest_offset", "compliance", "creep", "sensor_offset",
    "none", "drift", "temperature", "stiffening"};
#define GEN_FX_IN_LIBRARY(e) ((e) >= 0 && (e) < GEN_FX_NONE)

GEN_UNUSED static int gen_fx_index(const char *name)
{
    int i;
    for (i = 0; i < GEN_FX_COUNT; ++i)
        if (strcmp(name, gen_fx_names[i]) == 0) return i;
    return -1;
}

enum { GEN_CTRL_FORCE = 0, GEN_CTRL_DISP = 1 };
enum { GEN_KIND_EXT, GEN_KIND_CON, GEN_KIND_CYC };
enum { GEN_STOP_BEFORE, GEN_STOP_AT, GEN_STOP_THROUGH };
GEN_UNUSED static const char *const gen_kind_names[3] = {"extension", "contraction", "cycle"};
GEN_UNUSED static const char *const gen_stop_names[3] = {"before", "at", "through"};

/* What may be drawn. gen_family_default() is the whole family; tests
 * narrow it (fix the control mode or the effect, cap the size). */
typedef struct gen_family {
    int control;               /* -1 draw (1:1), else GEN_CTRL_*              */
    int effect;                /* -1 draw uniformly over all, else GEN_FX_*   */
    int folds_min, folds_max;
    int spec_min, spec_max;    /* specimens                                   */
    int tps_min, tps_max;      /* trials per specimen                         */
    double fs_min, fs_max;     /* sampling rate [Hz], log-uniform             */
    int nfast_min, nfast_max;  /* samples on one leg at the fastest rate      */
    int nrates_min, nrates_max;/* distinct rates per file, 1..3               */
    double p_kind[3];          /* extension, contraction, cycle               */
    double p_stop[3];          /* before, at, through the instability         */
    double noise_rel_min, noise_rel_max; /* noise SD / scale of the measured
                                  channel (force control: n*l1 [mm]; displacement
                                  control: the peak force [N]), log-uniform   */
    double phi_max;            /* AR(1) lag-1 coefficient, uniform [0, phi_max] */
    double scatter_max;        /* per-parameter log-SD of specimen scatter,
                                  each drawn uniform [0, scatter_max]         */
    double law_spread;         /* log-SD of the nominal law around Table S1   */
    double p_stepwise, p_hold, p_reversal; /* per trial                       */
    double amp_scale;          /* multiplies every drawn effect size (1)      */
    int max_samples;           /* cap on samples per file (0: none)           */
    int cycles_only;           /* 1: no forced extension/contraction pair     */
    int substeps;              /* integration steps per sample interval (16)  */
} gen_family;

GEN_UNUSED static gen_family gen_family_default(void)
{
    gen_family f;
    memset(&f, 0, sizeof f);
    f.control = -1;
    f.effect = -1;
    f.folds_min = 1; f.folds_max = 4;
    f.spec_min = 1; f.spec_max = 10;
    f.tps_min = 1; f.tps_max = 4;
    f.fs_min = 1.0; f.fs_max = 20.0;
    f.nfast_min = 25; f.nfast_max = 50;
    f.nrates_min = 1; f.nrates_max = 3;
    f.p_kind[0] = 0.4; f.p_kind[1] = 0.35; f.p_kind[2] = 0.25;
    f.p_stop[0] = f.p_stop[1] = f.p_stop[2] = 1.0 / 3.0;
    f.noise_rel_min = 0.004; f.noise_rel_max = 0.02;
    f.phi_max = 0.8;
    f.scatter_max = 0.08;
    f.law_spread = 0.12;
    f.p_stepwise = 0.3; f.p_hold = 0.6; f.p_reversal = 0.6;
    f.amp_scale = 1.0;
    f.max_samples = 0;
    f.substeps = 16;
    return f;
}

/* The S10 protocol as the SI states it: ten specimens, each with
 * extension trials from F = 0 up to the first instability and contraction
 * trials from the open state under decreasing, negative force down to the
 * second, every trial ending at its instability; continuous ramps at two
 * rates with holds and small reversals; force control, AR(1) noise. */
GEN_UNUSED static gen_family gen_family_s10(void)
{
    gen_family f = gen_family_default();
    f.control = GEN_CTRL_FORCE;
    f.spec_min = f.spec_max = 10;
    f.tps_min = f.tps_max = 4;
    f.nrates_min = f.nrates_max = 2;
    f.p_kind[0] = 0.5; f.p_kind[1] = 0.5; f.p_kind[2] = 0.0;
    f.p_stop[0] = 0.0; f.p_stop[1] = 1.0; f.p_stop[2] = 0.0;
    f.p_stepwise = 0.0;
    return f;
}

/* Load-unload cycles from the closed state through both instabilities
 * (the most common test on a universal testing machine), 3-5 specimens,
 * 2-3 cycles each: the narrowest protocol of the family, where a start
 * from the first loading branch always exists. */
GEN_UNUSED static gen_family gen_family_cycles(void)
{
    gen_family f = gen_family_default();
    f.spec_min = 3; f.spec_max = 5;
    f.tps_min = 2; f.tps_max = 3;
    f.p_kind[0] = 0.0; f.p_kind[1] = 0.0; f.p_kind[2] = 1.0;
    f.cycles_only = 1;
    return f;
}

/* One trial as planned: the command history (force [N] or crosshead [mm])
 * as waypoints joined by straight ramps (a hold repeats a value). */
typedef struct gen_trial_plan {
    int specimen;              /* 0-based                                     */
    int kind, stop, stepwise, start_open;
    double start_F;            /* force at the start (<= 0 when open)         */
    double rate;               /* command units per second                    */
    double step;               /* stepwise: command increment                 */
    int stop_after;            /* GEN_STOP_AT: samples kept after the instability */
    int nholds, nrevs;
    int nwp;
    double wt[GEN_MAX_WP], wv[GEN_MAX_WP];
    double t_session;          /* session clock at the trial start [s]        */
    double dt_grid;            /* sample interval: stepwise levels change just
                                  after a sample                              */
} gen_trial_plan;

/* Everything drawn for one file (or one set of per-specimen files). */
typedef struct gen_protocol {
    unsigned long long seed;
    int control, effect, folds, nspec, tps, ntrial, gravity;
    double R, fs, noise_sd, noise_phi;   /* noise in the measured channel    */
    double law_nom[5];                   /* k1 k2 k3 [N/mm^2], l1 l2 [mm]    */
    double scatter[5];                   /* per-parameter log-SD             */
    double spec_law[GEN_MAX_SPEC][5];
    double imperf[GEN_MAX_SPEC][GEN_MAX_FOLDS]; /* relative fold-to-fold l1, l2 spread (1e-4) */
    int nrates;
    double rates_rel[3];                 /* rate multipliers                 */
    /* effect parameters (zero unless drawn) */
    double c, Ff, W, w0, C, kv, tau, d0;
    double drift_rate;                   /* load cell drift [N/s]            */
    double temp_amp, temp_period, temp_phase, temp_alpha, temp_beta; /* K, s, rad, mm/K, 1/K */
    double kq;                           /* open-branch stiffening [N/mm^3]  */
    gen_trial_plan plan[GEN_MAX_TRIAL];
    int col_order[5];                    /* column permutation in the CSV    */
    int substeps;
} gen_protocol;

/* The simulated records (all trials, all specimens, in order). */
typedef struct gen_dataset {
    int n, ntrial;
    int *trial, *spec;         /* (n) 1-based ids                             */
    double *t, *F, *u;         /* (n) recorded: trial time, force, displacement */
    double *clean;             /* (n) the measured channel without noise      */
    int trial_start[GEN_MAX_TRIAL + 1];
    int event[GEN_MAX_TRIAL];  /* first sample after the first instability, -1 none */
    int cap;
} gen_dataset;

GEN_UNUSED static void gen_dataset_free(gen_dataset *d)
{
    free(d->trial);
    memset(d, 0, sizeof *d);
}

/* ---- random draws ---- */
GEN_UNUSED static double gen_u01(unsigned long long *s) { return gen_uniform(s); }
GEN_UNUSED static double gen_unif(unsigned long long *s, double a, double b) { return a + (b - a) * gen_uniform(s); }
GEN_UNUSED static double gen_logu(unsigned long long *s, double a, double b) { return a * exp(log(b / a) * gen_uniform(s)); }
GEN_UNUSED static int gen_int(unsigned long long *s, int a, int b) /* uniform in a..b */
{
    int k = a + (int)floor((double)(b - a + 1) * gen_uniform(s));
    return k > b ? b : k;
}

/* ---- the fold law, evaluated here (not with the library) ----
 * q = {k1, k2, k3, l1, l2}: force per length f(x) [N/mm] of the opening
 * relative to the stress-free one, x; slope k1 below l1, k2 up to l2, k3
 * beyond; plus kq max(0, x - l2)^2 when the stiffening effect is on. */
GEN_UNUSED static double gen_fl(const double *q, double kq, double x, double *slope)
{
    double f1 = q[0] * q[3], f2 = f1 + q[1] * (q[4] - q[3]);
    if (x < q[3]) { *slope = q[0]; return q[0] * x; }
    if (x < q[4]) { *slope = q[1]; return f1 + q[1] * (x - q[3]); }
    *slope = q[2] + 2.0 * kq * (x - q[4]);
    return f2 + q[2] * (x - q[4]) + kq * (x - q[4]) * (x - q[4]);
}

/* per-fold state and constants of one specimen */
typedef struct gen_chain {
    int n;
    double q[GEN_MAX_FOLDS][5];
    double g[GEN_MAX_FOLDS];   /* extra load on fold i from the rings below it [N] */
    double Lc, kq, c, Ff, w0, kv, tau, eta;
    int instant;
    double w[GEN_MAX_FOLDS], Q[GEN_MAX_FOLDS];
} gen_chain;

/* fold force [N] of fold i at opening w, softening factor s */
GEN_UNUSED static double gen_phi(const gen_chain *ch, int i, double w, double s, double *slope)
{
    double k, f = gen_fl(ch->q[i], ch->kq, w - ch->w0, &k);
    *slope = ch->Lc * s * k;
    return ch->Lc * s * f;
}

/* One implicit step of fold i under the load P over dt: the root of the
 * increasing function h(w) = phi(w) + A (w - wk) + Bq = target, with
 * Coulomb friction as a stick test and contact as w >= 0. Writes the new
 * opening and creep force; returns dw/dP (0 when stuck or in contact). */
GEN_UNUSED static double gen_fold_step(gen_chain *ch, int i, double P, double dt, double s, double *w_out, double *Q_out)
{
    /* instant: a relaxation at frozen time (the creep arm acts as a spring) */
    double wk = ch->w[i], ex = ch->kv > 0.0 ? (ch->instant ? 1.0 : exp(-dt / ch->tau)) : 0.0;
    double Ac = ch->kv > 0.0 ? (ch->instant ? ch->Lc * ch->kv : ch->Lc * ch->kv * ch->tau / dt * (1.0 - ex)) : 0.0;
    double Bq = ch->kv > 0.0 ? ch->Q[i] * ex : 0.0;
    double A = ((ch->instant ? 0.0 : ch->c) + ch->eta) / dt + Ac, k, g0, target, lo, hi, w, step, dwdP = 0.0;
    int it;
    g0 = gen_phi(ch, i, wk, s, &k) + Bq - P;
    if (g0 < -ch->Ff) target = P - ch->Ff;
    else if (g0 > ch->Ff) target = P + ch->Ff;
    else { *w_out = wk; *Q_out = Bq; return 0.0; }
    /* r(w) = h(w) - target is increasing and piecewise smooth: Newton from
     * wk, safeguarded by the bracket the signs of r build up (bisection
     * once both ends are known) */
    (void)step;
    lo = -1e300; hi = 1e300;
    w = wk;
    for (it = 0; it < 200; ++it) {
        double r = gen_phi(ch, i, w, s, &k) + A * (w - wk) + Bq - target, wn;
        if (r > 0.0) hi = w; else if (r < 0.0) lo = w; else break;
        k += A;
        dwdP = 1.0 / k;
        wn = w - r / k;
        if (!(wn > lo && wn < hi)) wn = (lo > -1e300 && hi < 1e300) ? 0.5 * (lo + hi) : (r > 0.0 ? w - 1.0 : w + 1.0);
        if (fabs(wn - w) < 1e-14 * (1.0 + fabs(w)) || hi - lo < 1e-14) { w = wn; break; }
        w = wn;
    }
    if (w < 0.0) { w = 0.0; dwdP = 0.0; }
    *w_out = w;
    *Q_out = Bq + Ac * (w - wk);
    return dwdP;
}

/* all folds one step under the end force F; returns sum of openings and,
 * in *dsum, d(sum)/dF; commit = 1 stores the new state */
GEN_UNUSED static double gen_chain_step(gen_chain *ch, double F, double dt, double s, int commit, double *dsum)
{
    double sum = 0.0, ds = 0.0, w, Q;
    int i;
    for (i = 0; i < ch->n; ++i) {
        ds += gen_fold_step(ch, i, F + ch->g[i], dt, s, &w, &Q);
        sum += w;
        if (commit) { ch->w[i] = w; ch->Q[i] = Q; }
    }
    if (dsum) *dsum = ds;
    return sum;
}

/* phase of fold i: 0 closed side, 1 spinodal, 2 open side */
GEN_UNUSED static int gen_fold_phase(const gen_chain *ch, int i)
{
    double x = ch->w[i] - ch->w0;
    return x < ch->q[i][3] ? 0 : x < ch->q[i][4] ? 1 : 2;
}

/* static opening of fold i under load P on the closed (branch 0) or open
 * (branch 2) branch; contact keeps w >= 0 */
GEN_UNUSED static double gen_fold_static(const gen_chain *ch, int i, double P, double s, int branch)
{
    const double *q = ch->q[i];
    double p = P / (ch->Lc * s), f2 = q[0] * q[3] + q[1] * (q[4] - q[3]), x;
    if (branch == 0) x = p / q[0];
    else if (ch->kq > 0.0) {
        double a = ch->kq, b = q[2], cc = f2 - p; /* a e^2 + b e + cc = 0, e >= 0 */
        x = q[4] + (-b + sqrt(b * b - 4.0 * a * cc)) / (2.0 * a);
    } else x = q[4] + (p - f2) / q[2];
    x += ch->w0;
    return x < 0.0 ? 0.0 : x;
}

/* session-time effects */
GEN_UNUSED static double gen_temp(const gen_protocol *p, double ts)
{
    return p->temp_amp != 0.0 ? p->temp_amp * sin(2.0 * 3.14159265358979323846 * ts / p->temp_period + p->temp_phase) : 0.0;
}

GEN_UNUSED static void gen_chain_setup(const gen_protocol *p, int sp, gen_chain *ch)
{
    int i, j;
    double gs = p->gravity == MFT_CAL_GRAVITY_FREE_END_DOWN ? 1.0 : p->gravity == MFT_CAL_GRAVITY_FREE_END_UP ? -1.0 : 0.0;
    double kneg = 0.0;
    memset(ch, 0, sizeof *ch);
    ch->n = p->folds;
    ch->Lc = 2.0 * 3.14159265358979323846 * p->R;
    for (i = 0; i < ch->n; ++i) {
        for (j = 0; j < 5; ++j) ch->q[i][j] = p->spec_law[sp][j];
        ch->q[i][3] *= 1.0 + p->imperf[sp][i];
        ch->q[i][4] *= 1.0 + p->imperf[sp][i];
        ch->g[i] = gs * p->W * (double)(ch->n - i);
        if (-ch->q[i][1] > kneg) kneg = -ch->q[i][1];
    }
    ch->kq = p->kq; ch->c = p->c; ch->Ff = p->Ff; ch->w0 = p->w0; ch->kv = p->kv; ch->tau = p->tau > 0 ? p->tau : 1.0;
    /* numerical viscosity per unit time step: keeps every step a monotone
     * root problem through the spinodal; multiplied by dt in gen_run */
    ch->eta = 1.3 * ch->Lc * kneg * (1.0 + fabs(p->temp_beta * p->temp_amp));
}

/* the critical values of one specimen: F1 (first fold at l1 under rising
 * force), F1all (last fold), F2 (first fold at l2 under falling force),
 * F2all (last fold), including gravity and friction */
GEN_UNUSED static void gen_crit(const gen_chain *ch, double *F1, double *F1all, double *F2, double *F2all)
{
    int i;
    *F1 = 1e300; *F1all = -1e300; *F2 = -1e300; *F2all = 1e300;
    for (i = 0; i < ch->n; ++i) {
        const double *q = ch->q[i];
        double f1 = ch->Lc * q[0] * q[3] - ch->g[i] + ch->Ff, f2 = ch->Lc * (q[0] * q[3] + q[1] * (q[4] - q[3])) - ch->g[i] - ch->Ff;
        if (f1 < *F1) *F1 = f1;
        if (f1 > *F1all) *F1all = f1;
        if (f2 > *F2) *F2 = f2;
        if (f2 < *F2all) *F2all = f2;
    }
}

/* crosshead position of the chain at static force F on a branch */
GEN_UNUSED static double gen_X_static(const gen_protocol *p, const gen_chain *ch, double F, int branch)
{
    double X = p->C * F + p->d0;
    int i;
    for (i = 0; i < ch->n; ++i) X += gen_fold_static(ch, i, F + ch->g[i], 1.0, branch);
    return X;
}

/* ---- planning one trial's command ---- */
typedef struct gen_leg { double a, b; } gen_leg;

GEN_UNUSED static void gen_wp(gen_trial_plan *pl, double dt, double v)
{
    if (pl->nwp >= GEN_MAX_WP) return;
    pl->wt[pl->nwp] = (pl->nwp ? pl->wt[pl->nwp - 1] : 0.0) + dt;
    pl->wv[pl->nwp] = v;
    pl->nwp++;
}

/* a leg a -> b at the plan's rate with optional hold and reversal */
GEN_UNUSED static void gen_plan_leg(gen_trial_plan *pl, double a, double b, int hold, int rev, unsigned long long *rng)
{
    double r = pl->rate, L = fabs(b - a), dir = b > a ? 1.0 : -1.0, x = a;
    double ph = hold ? gen_unif(rng, 0.25, 0.8) : 2.0, pr = rev ? gen_unif(rng, 0.2, 0.75) : 2.0;
    if (L <= 0.0) return;
    for (;;) {
        double next = ph < pr ? ph : pr;
        if (next > 1.0) break;
        {
            double v = a + dir * next * L;
            gen_wp(pl, fabs(v - x) / r, v);
            x = v;
            if (next == ph) { gen_wp(pl, gen_unif(rng, 0.3, 1.0) * L / r, v); ph = 2.0; pl->nholds++; }
            else {
                double d = gen_unif(rng, 0.04, 0.12) * L;
                gen_wp(pl, d / r, v - dir * d);
                gen_wp(pl, d / r, v);
                pr = 2.0; pl->nrevs++;
            }
        }
    }
    gen_wp(pl, fabs(b - x) / r, b);
}

/* ---- drawing a protocol ---- */
GEN_UNUSED static int gen_law_ok(const double *q)
{
    double f1 = q[0] * q[3], f2 = f1 + q[1] * (q[4] - q[3]);
    return q[0] > 0 && q[1] < 0 && q[2] > 0 && q[3] > 0 && q[4] > q[3] && f2 < -0.12 * f1 && f2 > -0.8 * f1;
}

GEN_UNUSED static int gen_draw(gen_protocol *p, unsigned long long seed, const gen_family *fam)
{
    static const double s1[5] = {0.9, -0.2, 0.6, 0.2, 1.3};
    unsigned long long rng = seed * 0x9E3779B97F4A7C15ULL + 0x51ED270B27ULL;
    int i, j, sp, t, tries, total_legs;
    double scale_meas, f1nom, Lc, dt, tsess = 0.0, nfast;
    gen_chain ch;
    memset(p, 0, sizeof *p);
    p->seed = seed;
    for (i = 0; i < 8; ++i) gen_u01(&rng);
    p->control = fam->control >= 0 ? fam->control : (gen_u01(&rng) < 0.5 ? GEN_CTRL_FORCE : GEN_CTRL_DISP);
    p->effect = fam->effect >= 0 ? fam->effect : gen_int(&rng, 0, GEN_FX_COUNT - 1);
    if (p->effect >= GEN_FX_COUNT) return -1;
    p->folds = gen_int(&rng, fam->folds_min, fam->folds_max);
    if (p->folds < 1 || p->folds > GEN_MAX_FOLDS) return -1;
    {
        static const double radii[4] = {1.5, 2.0, 2.0, 3.0};
        p->R = radii[gen_int(&rng, 0, 3)];
    }
    p->nspec = gen_int(&rng, fam->spec_min, fam->spec_max);
    p->tps = gen_int(&rng, fam->tps_min, fam->tps_max);
    if (p->nspec < 1 || p->nspec > GEN_MAX_SPEC || p->tps < 1 || p->tps > GEN_MAX_TPS) return -1;
    p->ntrial = p->nspec * p->tps;
    p->fs = gen_logu(&rng, fam->fs_min, fam->fs_max);
    p->noise_phi = gen_unif(&rng, 0.0, fam->phi_max);
    p->substeps = fam->substeps > 0 ? fam->substeps : 16;
    for (tries = 0; tries < 1000; ++tries) {
        for (j = 0; j < 5; ++j) p->law_nom[j] = s1[j] * exp(fam->law_spread * gen_normal(&rng));
        if (gen_law_ok(p->law_nom)) break;
    }
    if (tries == 1000) return -1;
    for (j = 0; j < 5; ++j) p->scatter[j] = gen_unif(&rng, 0.0, fam->scatter_max);
    for (sp = 0; sp < p->nspec; ++sp) {
        for (tries = 0; tries < 1000; ++tries) {
            for (j = 0; j < 5; ++j) p->spec_law[sp][j] = p->law_nom[j] * exp(p->scatter[j] * gen_normal(&rng));
            if (gen_law_ok(p->spec_law[sp])) break;
        }
        if (tries == 1000) return -1;
        for (i = 0; i < p->folds; ++i) p->imperf[sp][i] = 1e-4 * gen_normal(&rng);
    }
    Lc = 2.0 * 3.14159265358979323846 * p->R;
    f1nom = Lc * p->law_nom[0] * p->law_nom[3];
    scale_meas = p->control == GEN_CTRL_FORCE ? p->folds * p->law_nom[3] : f1nom;
    p->noise_sd = scale_meas * gen_logu(&rng, fam->noise_rel_min, fam->noise_rel_max);
    p->gravity = gen_int(&rng, 0, 3);
    /* the hidden effect and its size */
    {
        double a = fam->amp_scale > 0 ? fam->amp_scale : 1.0, dts = 1.0 / p->fs;
        switch (p->effect) {
        case GEN_FX_DAMPING: p->c = a * gen_logu(&rng, 1.0, 4.0) * dts * Lc * p->law_nom[2]; break;
        case GEN_FX_FRICTION: p->Ff = a * gen_unif(&rng, 0.05, 0.15) * f1nom; break;
        case GEN_FX_GRAVITY:
            p->gravity = gen_u01(&rng) < 0.5 ? MFT_CAL_GRAVITY_FREE_END_DOWN : MFT_CAL_GRAVITY_FREE_END_UP;
            p->W = a * gen_unif(&rng, 0.03, 0.08) * f1nom;
            break;
        case GEN_FX_REST_OFFSET: p->w0 = a * gen_unif(&rng, 0.15, 0.4) * p->law_nom[3]; break;
        case GEN_FX_COMPLIANCE: p->C = a * gen_logu(&rng, 0.3, 3.0) / (Lc * p->law_nom[0]); break;
        case GEN_FX_CREEP: p->kv = a * gen_unif(&rng, 0.15, 0.35) * p->law_nom[0]; break; /* tau set below */
        case GEN_FX_SENSOR_OFFSET:
            p->d0 = a * (gen_u01(&rng) < 0.5 ? -1.0 : 1.0) * gen_unif(&rng, 0.1, 0.3) * p->folds * p->law_nom[3];
            break;
        case GEN_FX_DRIFT: /* force change over a mean trial; made a rate below */
            p->drift_rate = a * (gen_u01(&rng) < 0.5 ? -1.0 : 1.0) * gen_unif(&rng, 0.04, 0.1) * f1nom;
            break;
        case GEN_FX_TEMPERATURE:
            p->temp_amp = 2.0;
            p->temp_alpha = a * gen_unif(&rng, 0.04, 0.1) * p->folds * p->law_nom[3] / p->temp_amp;
            p->temp_beta = a * gen_unif(&rng, 0.02, 0.05) / p->temp_amp;
            p->temp_phase = gen_unif(&rng, 0.0, 6.283185307179586);
            break;
        case GEN_FX_STIFFENING: p->kq = a * gen_unif(&rng, 0.5, 1.5) * p->law_nom[2]; break;
        default: break;
        }
    }
    /* rates: multipliers q^j of the fastest, leg samples nfast at the fastest */
    {
        int lo = fam->nrates_min < 1 ? 1 : fam->nrates_min > 3 ? 3 : fam->nrates_min;
        int hi = fam->nrates_max < lo ? lo : fam->nrates_max > 3 ? 3 : fam->nrates_max;
        p->nrates = gen_int(&rng, lo, hi);
    }
    {
        double q = gen_unif(&rng, 2.0, 3.0);
        for (j = 0; j < p->nrates; ++j) p->rates_rel[j] = pow(q, -(double)j);
    }
    nfast = (double)gen_int(&rng, fam->nfast_min, fam->nfast_max);
    dt = 1.0 / p->fs;
    /* column order of the CSV */
    for (j = 0; j < 5; ++j) p->col_order[j] = j;
    for (j = 4; j > 0; --j) { int k = gen_int(&rng, 0, j), tmp = p->col_order[j]; p->col_order[j] = p->col_order[k]; p->col_order[k] = tmp; }
    /* trials */
    total_legs = 0;
    for (sp = 0; sp < p->nspec; ++sp) {
        double F1, F1all, F2, F2all, sfac = 1.0 + fabs(p->temp_beta * p->temp_amp) + 0.05;
        gen_chain_setup(p, sp, &ch);
        gen_crit(&ch, &F1, &F1all, &F2, &F2all);
        for (t = 0; t < p->tps; ++t) {
            gen_trial_plan *pl = &p->plan[sp * p->tps + t];
            double top, bot, v0, crit1, crit2, range;
            int hold = gen_u01(&rng) < fam->p_hold, rev = gen_u01(&rng) < fam->p_reversal, leg_h, leg_r, nlegs;
            memset(pl, 0, sizeof *pl);
            pl->specimen = sp;
            {
                double r = gen_u01(&rng);
                pl->kind = r < fam->p_kind[0] ? GEN_KIND_EXT : r < fam->p_kind[0] + fam->p_kind[1] ? GEN_KIND_CON : GEN_KIND_CYC;
            }
            if (p->tps >= 2 && t == 0 && !fam->cycles_only) pl->kind = GEN_KIND_EXT; /* every specimen that */
            if (p->tps >= 2 && t == 1 && !fam->cycles_only) pl->kind = GEN_KIND_CON; /* has two trials sees both branches */
            {
                double r = gen_u01(&rng);
                pl->stop = r < fam->p_stop[0] ? GEN_STOP_BEFORE : r < fam->p_stop[0] + fam->p_stop[1] ? GEN_STOP_AT : GEN_STOP_THROUGH;
                if (pl->kind == GEN_KIND_CYC) pl->stop = GEN_STOP_THROUGH;
            }
            pl->stepwise = gen_u01(&rng) < fam->p_stepwise;
            pl->start_open = pl->kind == GEN_KIND_CON;
            pl->start_F = pl->start_open ? gen_unif(&rng, 0.0, 0.5) * F2 : 0.0;
            pl->stop_after = gen_int(&rng, 1, 6);
            if (p->control == GEN_CTRL_FORCE) {
                top = F1all * sfac * gen_unif(&rng, 1.08, 1.25);
                bot = F2all * sfac * gen_unif(&rng, 1.15, 1.5);
                crit1 = F1 / sfac; crit2 = F2 / sfac;
                v0 = pl->start_F;
            } else {
                /* crosshead: beyond every fold's open state at F = 0; back
                 * down to just above the closed state */
                top = gen_X_static(p, &ch, 0.0, 2) + p->folds * gen_unif(&rng, 0.1, 0.4) * p->law_nom[3];
                bot = gen_X_static(p, &ch, 0.0, 0) + p->folds * gen_unif(&rng, 0.05, 0.3) * p->law_nom[3];
                crit1 = gen_X_static(p, &ch, F1 / sfac, 0);
                crit2 = gen_X_static(p, &ch, F2 / sfac, 2);
                v0 = pl->start_open ? gen_X_static(p, &ch, pl->start_F, 2) : gen_X_static(p, &ch, 0.0, 0);
            }
            range = pl->kind == GEN_KIND_CON ? fabs(v0 - bot) : fabs(top - v0);
            pl->rate = range / (nfast * dt) * p->rates_rel[gen_int(&rng, 0, p->nrates - 1)];
            pl->step = pl->stepwise ? range * gen_unif(&rng, 0.03, 0.08) : 0.0;
            pl->t_session = tsess;
            pl->dt_grid = dt;
            nlegs = pl->kind == GEN_KIND_CYC ? 3 : 2;
            leg_h = gen_int(&rng, 0, nlegs - 1);
            leg_r = gen_int(&rng, 0, nlegs - 1);
            gen_wp(pl, 0.0, v0);
            gen_wp(pl, gen_unif(&rng, 1.0, 4.0) * dt, v0); /* a short rest before loading */
            if (pl->kind == GEN_KIND_EXT) {
                if (pl->stop == GEN_STOP_BEFORE) gen_plan_leg(pl, v0, v0 + (crit1 - v0) * gen_unif(&rng, 0.8, 0.97), hold, rev, &rng);
                else {
                    gen_plan_leg(pl, v0, top, hold && leg_h == 0, rev && leg_r == 0, &rng);
                    if (pl->stop == GEN_STOP_THROUGH && gen_u01(&rng) < 0.6) {
                        double back = p->control == GEN_CTRL_FORCE ? 0.0 : gen_X_static(p, &ch, 0.0, 2);
                        gen_plan_leg(pl, top, back, hold && leg_h == 1, rev && leg_r == 1, &rng);
                    }
                }
            } else if (pl->kind == GEN_KIND_CON) {
                if (pl->stop == GEN_STOP_BEFORE) gen_plan_leg(pl, v0, v0 + (crit2 - v0) * gen_unif(&rng, 0.8, 0.97), hold, rev, &rng);
                else {
                    gen_plan_leg(pl, v0, bot, hold && leg_h == 0, rev && leg_r == 0, &rng);
                    if (pl->stop == GEN_STOP_THROUGH && gen_u01(&rng) < 0.6) {
                        double back = p->control == GEN_CTRL_FORCE ? 0.0 : gen_X_static(p, &ch, 0.0, 0) + 0.02 * p->law_nom[3];
                        gen_plan_leg(pl, bot, back, hold && leg_h == 1, rev && leg_r == 1, &rng);
                    }
                }
            } else {
                double end = p->control == GEN_CTRL_FORCE ? 0.0 : bot;
                double low = p->control == GEN_CTRL_FORCE ? bot : gen_X_static(p, &ch, 0.0, 0) + 0.01 * p->law_nom[3];
                gen_plan_leg(pl, v0, top, hold && leg_h == 0, rev && leg_r == 0, &rng);
                gen_plan_leg(pl, top, low, hold && leg_h == 1, rev && leg_r == 1, &rng);
                gen_plan_leg(pl, low, end, hold && leg_h == 2, rev && leg_r == 2, &rng);
            }
            gen_wp(pl, gen_unif(&rng, 1.0, 3.0) * dt, pl->wv[pl->nwp - 1]);
            {   /* the machine changes segment at a sample (its control tick):
                 * the command is linear between samples */
                int k;
                for (k = 1; k < pl->nwp; ++k) {
                    double tk = dt * ceil(pl->wt[k] / dt - 1e-9);
                    if (tk <= pl->wt[k - 1] + 0.5 * dt) tk = pl->wt[k - 1] + dt;
                    pl->wt[k] = tk;
                }
            }
            if (p->control == GEN_CTRL_DISP) {
                /* the crosshead never pushes the closed chain into contact
                 * (hard contact: no force would reach it) */
                double floor_X = gen_X_static(p, &ch, 0.0, 0) + 0.002 * p->folds * p->law_nom[3] +
                                 2.0 * fabs(p->temp_alpha * p->temp_amp);
                int k;
                for (k = 0; k < pl->nwp; ++k) if (pl->wv[k] < floor_X) pl->wv[k] = floor_X;
            }
            tsess += pl->wt[pl->nwp - 1] + gen_unif(&rng, 20.0, 90.0);
            total_legs += nlegs;
        }
    }
    (void)total_legs;
    /* time-scale effects: creep time a fraction of a typical trial; the
     * temperature cycle and the drift span the session */
    if (p->effect == GEN_FX_CREEP) {
        double mean = 0.0;
        for (t = 0; t < p->ntrial; ++t) mean += p->plan[t].wt[p->plan[t].nwp - 1];
        p->tau = gen_unif(&rng, 0.1, 0.3) * mean / p->ntrial;
    }
    {
        double mean = 0.0;
        for (t = 0; t < p->ntrial; ++t) mean += p->plan[t].wt[p->plan[t].nwp - 1];
        mean /= p->ntrial;
        if (p->effect == GEN_FX_TEMPERATURE) p->temp_period = gen_unif(&rng, 1.5, 4.0) * mean;
        if (p->effect == GEN_FX_DRIFT) p->drift_rate /= mean;
    }
    return 0;
}

/* ---- simulating the drawn protocol ---- */
GEN_UNUSED static double gen_cmd(const gen_trial_plan *pl, double t)
{
    int k;
    double v;
    if (pl->step > 0.0 && pl->dt_grid > 0.0) { /* the level set at the last sample before t */
        int j = (int)ceil(t / pl->dt_grid - 1e-7) - 1;
        t = j > 0 ? j * pl->dt_grid : 0.0;
    }
    if (t <= pl->wt[0]) v = pl->wv[0];
    else if (t >= pl->wt[pl->nwp - 1]) v = pl->wv[pl->nwp - 1];
    else {
        for (k = 1; k < pl->nwp && pl->wt[k] < t; ++k) {}
        v = pl->wt[k] > pl->wt[k - 1] ? pl->wv[k - 1] + (pl->wv[k] - pl->wv[k - 1]) * (t - pl->wt[k - 1]) / (pl->wt[k] - pl->wt[k - 1])
                                      : pl->wv[k];
    }
    if (pl->step > 0.0) { /* a staircase that never leaves the range of the waypoints */
        double lo = pl->wv[0], hi = pl->wv[0];
        for (k = 1; k < pl->nwp; ++k) { if (pl->wv[k] < lo) lo = pl->wv[k]; if (pl->wv[k] > hi) hi = pl->wv[k]; }
        v = pl->wv[0] + pl->step * floor((v - pl->wv[0]) / pl->step + 0.5);
        v = v < lo ? lo : v > hi ? hi : v;
    }
    return v;
}

/* displacement control: the end force F with sum_i w_i(F) + C F = Xt over
 * one step; sum w_i(F) is non-decreasing in F, so the root is bracketed
 * and found by Newton with bisection; F stays put while every fold sticks.
 * With friction and a rigid machine the roots can fill an interval (every
 * fold stuck over the stick band): the one nearest the force the step
 * starts from is taken, its edge (the force changes only as much as the
 * folds need to slide), not an arbitrary point inside */
GEN_UNUSED static int gen_solve_F(gen_chain *ch, double Xt, double C, double *Fio, double dt, double s)
{
    double F = *Fio, dG, G = gen_chain_step(ch, F, dt, s, 0, &dG) + C * F - Xt, lo, hi, step = 1e-3;
    int it, up = G < 0.0;
    if (fabs(G) < 1e-12) { gen_chain_step(ch, F, dt, s, 1, NULL); return 0; }
    lo = hi = F;
    for (it = 0; it < 80; ++it) {
        double Fn = G < 0.0 ? lo + step : hi - step, Gn = gen_chain_step(ch, Fn, dt, s, 0, &dG) + C * Fn - Xt;
        if (G < 0.0) { if (Gn >= -1e-12) { hi = Fn; break; } lo = Fn; }
        else { if (Gn <= 1e-12) { lo = Fn; break; } hi = Fn; }
        step *= 2.0;
    }
    if (it == 80) { if (getenv("GEN_DEBUG")) fprintf(stderr, "solve_F: X %g F %g G %g w0 %g\n", Xt, *Fio, G, ch->w[0]); return -1; } /* no force reaches the crosshead position */
    F = 0.5 * (lo + hi);
    for (it = 0; it < 200; ++it) {
        double Fn;
        G = gen_chain_step(ch, F, dt, s, 0, &dG) + C * F - Xt;
        if (fabs(G) < 1e-12 && dG + C > 0.0) break;
        if (up ? G >= -1e-12 : G > 1e-12) hi = F; else lo = F;
        Fn = dG + C > 0.0 ? F - G / (dG + C) : 0.5 * (lo + hi);
        if (!(Fn > lo && Fn < hi)) Fn = 0.5 * (lo + hi);
        if (hi - lo < 1e-13) { if (!(dG + C > 0.0)) F = up ? hi : lo; break; }
        F = Fn;
    }
    gen_chain_step(ch, F, dt, s, 1, NULL);
    *Fio = F;
    return 0;
}

GEN_UNUSED static int gen_ds_push(gen_dataset *d, int trial, int spec, double t, double F, double u, double clean)
{
    if (d->n == d->cap) {
        int nc = d->cap ? 2 * d->cap : 4096;
        size_t bi = sizeof(int) * 2 * (size_t)nc, bd = sizeof(double) * 4 * (size_t)nc;
        char *m = (char *)malloc(bi + bd);
        if (!m) return -1;
        if (d->n) {
            memcpy(m, d->trial, sizeof(int) * (size_t)d->n);
            memcpy(m + sizeof(int) * (size_t)nc, d->spec, sizeof(int) * (size_t)d->n);
            memcpy(m + bi, d->t, sizeof(double) * (size_t)d->n);
            memcpy(m + bi + sizeof(double) * (size_t)nc, d->F, sizeof(double) * (size_t)d->n);
            memcpy(m + bi + 2 * sizeof(double) * (size_t)nc, d->u, sizeof(double) * (size_t)d->n);
            memcpy(m + bi + 3 * sizeof(double) * (size_t)nc, d->clean, sizeof(double) * (size_t)d->n);
        }
        free(d->trial);
        d->trial = (int *)m;
        d->spec = d->trial + nc;
        d->t = (double *)(m + bi);
        d->F = d->t + nc;
        d->u = d->F + nc;
        d->clean = d->u + nc;
        d->cap = nc;
    }
    d->trial[d->n] = trial; d->spec[d->n] = spec; d->t[d->n] = t;
    d->F[d->n] = F; d->u[d->n] = u; d->clean[d->n] = clean;
    d->n++;
    return 0;
}

/* Simulate every trial of p; returns 0, or -1 (no memory, cap exceeded,
 * or a displacement step without a force: crosshead below contact). */
GEN_UNUSED static int gen_run(const gen_protocol *p, const gen_family *fam, gen_dataset *d)
{
    unsigned long long rng = p->seed * 0xD1B54A32D192ED03ULL + 0x2545F4914F6CDD1DULL;
    int tr, i, K = p->substeps > 0 ? p->substeps : 16, rc = 0;
    /* rate effects: the transients (a snap slowed by damping or by the creep
     * arm) are resolved with 64x more steps (converged to 3 % of the noise
     * against 4x more again) */
    if ((p->c > 0.0 || p->kv > 0.0) && K < 1024) K *= 64;
    /* friction under displacement control: the stick and slip of the
     * folds through a snap are resolved with 16x more steps (seed 7111 of
     * tests/test_cal_matrix.c: its first trial, through three snaps open,
     * agrees with the CFT model at the drawn truth to 0.006 N, against
     * 0.32 N at 16 steps) */
    else if (p->Ff > 0.0 && p->control == GEN_CTRL_DISP && K < 1024) K *= 16;
    double dt = 1.0 / p->fs;
    memset(d, 0, sizeof *d);
    d->ntrial = p->ntrial;
    for (i = 0; i < 8; ++i) gen_u01(&rng);
    for (tr = 0; tr < p->ntrial && !rc; ++tr) {
        const gen_trial_plan *pl = &p->plan[tr];
        gen_chain ch;
        double T = pl->wt[pl->nwp - 1], t = 0.0, F, e, dts = dt / K, T0 = gen_temp(p, pl->t_session);
        int j, nsamp = (int)floor(T / dt + 1e-9) + 1, phase0[GEN_MAX_FOLDS], ev = -1, last;
        gen_chain_setup(p, pl->specimen, &ch);
        ch.eta *= dts;
        for (i = 0; i < ch.n; ++i) {
            /* an open start was reached by unloading from rest at F = 0:
             * friction holds the fold where the falling force left it */
            double P0 = ch.g[i] + (pl->start_open && pl->start_F + p->Ff < 0.0 ? pl->start_F + p->Ff : pl->start_open ? 0.0 : pl->start_F);
            ch.w[i] = gen_fold_static(&ch, i, P0, 1.0 - p->temp_beta * T0, pl->start_open ? 2 : 0);
            phase0[i] = gen_fold_phase(&ch, i);
        }
        F = pl->start_F;
        if (p->control == GEN_CTRL_DISP) { /* settle at the first crosshead position, at rest */
            double c = ch.c, kv = ch.kv, X0 = pl->wv[0] - p->d0;
            ch.c = 0.0; ch.kv = 0.0;
            for (j = 0; j < 60 && !rc; ++j) rc = gen_solve_F(&ch, X0, p->C, &F, dts, 1.0 - p->temp_beta * T0);
            ch.c = c; ch.kv = kv;
            for (i = 0; i < ch.n; ++i) phase0[i] = gen_fold_phase(&ch, i);
            if (rc) break;
        }
        e = p->noise_sd * gen_normal(&rng);
        d->trial_start[tr] = d->n;
        last = nsamp - 1;
        for (j = 0; j < nsamp && j <= last; ++j) {
            double meas, clean, rec, sum = 0.0, dT;
            int k;
            if (j > 0) {
                /* friction under displacement control, rate independent: a
                 * step of a stepwise crosshead is a fast move, and the stick
                 * and slip follow its path, so the substeps ramp it (else
                 * the first substep takes the whole step in one relaxation) */
                int ramp = pl->step > 0.0 && p->control == GEN_CTRL_DISP && p->Ff > 0.0 && ch.c == 0.0 && ch.kv == 0.0;
                double v0 = ramp ? gen_cmd(pl, t) : 0.0, v1 = ramp ? gen_cmd(pl, t + dt) : 0.0;
                for (k = 1; k <= K; ++k) {
                    double tk = t + k * dts, v = ramp ? v0 + (v1 - v0) * k / K : gen_cmd(pl, tk), ts = pl->t_session + tk,
                           s = 1.0 - p->temp_beta * gen_temp(p, ts);
                    if (p->control == GEN_CTRL_FORCE) {
                        F = v - p->drift_rate * tk;
                        gen_chain_step(&ch, F, dts, s, 1, NULL);
                    } else {
                        double Xt = v - p->d0 - p->temp_alpha * (gen_temp(p, ts) - T0);
                        if (gen_solve_F(&ch, Xt, p->C, &F, dts, s)) { rc = -1; break; }
                    }
                }
                if (rc) break;
                t = j * dt;
                if (ch.c == 0.0) { /* rate independent: a snap caught mid-way completes within the sample */
                    double s = 1.0 - p->temp_beta * gen_temp(p, pl->t_session + t), wl[GEN_MAX_FOLDS], dmax = 1.0;
                    int it;
                    ch.instant = 1;
                    for (it = 0; it < 400 && dmax > 1e-11; ++it) {
                        for (i = 0; i < ch.n; ++i) wl[i] = ch.w[i];
                        if (p->control == GEN_CTRL_FORCE) gen_chain_step(&ch, F, dts, s, 1, NULL);
                        else if (gen_solve_F(&ch, gen_cmd(pl, t) - p->d0 - p->temp_alpha * (gen_temp(p, pl->t_session + t) - T0), p->C, &F, dts, s)) { rc = -1; break; }
                        dmax = 0.0;
                        for (i = 0; i < ch.n; ++i) if (fabs(ch.w[i] - wl[i]) > dmax) dmax = fabs(ch.w[i] - wl[i]);
                    }
                    ch.instant = 0;
                    if (rc) break;
                }
            }
            for (i = 0; i < ch.n; ++i) {
                sum += ch.w[i];
                if (ev < 0 && gen_fold_phase(&ch, i) != phase0[i]) ev = j;
            }
            if (ev == j && pl->stop == GEN_STOP_AT && ev + pl->stop_after < last) last = ev + pl->stop_after;
            dT = gen_temp(p, pl->t_session + t) - T0;
            rec = gen_cmd(pl, t);
            if (j > 0) e = p->noise_phi * e + sqrt(1.0 - p->noise_phi * p->noise_phi) * p->noise_sd * gen_normal(&rng);
            if (p->control == GEN_CTRL_FORCE) {
                clean = sum + p->C * F + p->d0 + p->temp_alpha * dT;
                meas = clean + e;
                if (gen_ds_push(d, tr + 1, pl->specimen + 1, t, rec, meas, clean)) rc = -1;
            } else {
                clean = F + p->drift_rate * t;
                meas = clean + e;
                if (gen_ds_push(d, tr + 1, pl->specimen + 1, t, meas, rec, clean)) rc = -1;
            }
            if (fam && fam->max_samples > 0 && d->n > fam->max_samples) rc = -1;
            if (rc) break;
        }
        d->event[tr] = ev;
    }
    d->trial_start[d->ntrial] = d->n;
    if (rc) gen_dataset_free(d);
    return rc;
}

/* ---- writers ---- */
GEN_UNUSED static const char *const gen_gravity_names[4] = {"none", "free_end_down", "free_end_up", "horizontal"};

/* The "command" set-up key (docs/CALIBRATION.md section 1) when a trial
 * of the file is stepwise (gen_cmd: the level of each sample interval is
 * the one recorded at its end): "stepwise" alone when every trial is,
 * else "stepwise" and the numbers of those trials. sp < 0: every trial,
 * numbered 1, 2, ... as gen_write_csv writes them; sp >= 0: the trials of
 * that specimen, numbered 1, 2, ... as its export's Cycle column (or the
 * only, trial-th one when trial >= 1). Nothing when no trial is stepwise
 * (the default, a ramp). */
GEN_UNUSED static void gen_put_command(const gen_protocol *p, int sp, int trial, const char *key, gen_str *out)
{
    int t, k = 0, n = 0, ns = 0;
    for (t = 0; t < p->ntrial; ++t) {
        if (sp >= 0 && p->plan[t].specimen != sp) continue;
        ++k;
        if (trial >= 1 && k != trial) continue;
        ++n;
        ns += p->plan[t].step > 0.0;
    }
    if (ns == 0) return;
    gen_put(out, "%s stepwise", key);
    for (t = 0, k = 0; ns < n && t < p->ntrial; ++t) {
        if (sp >= 0 && p->plan[t].specimen != sp) continue;
        ++k;
        if (p->plan[t].step > 0.0) gen_put(out, " %d", sp >= 0 ? k : t + 1);
    }
    gen_put(out, "\n");
}

/* the library's CSV: header keys, one header line, all specimens */
GEN_UNUSED static void gen_write_csv(const gen_protocol *p, const gen_dataset *d, gen_str *out)
{
    static const char *const cn[5] = {"trial", "specimen", "t", "F", "u"};
    int i, j;
    gen_put(out, "# structure: cft\n# folds: %d\n# R: %g\n# control: %s\n# gravity: %s\n", p->folds, p->R,
            p->control == GEN_CTRL_FORCE ? "force" : "displacement", gen_gravity_names[p->gravity & 3]);
    gen_put_command(p, -1, 0, "# command:", out);
    gen_put(out, "# generator: gen_data family, seed %llu (protocol and effect not declared)\n", p->seed);
    for (j = 0; j < 5; ++j) gen_put(out, "%s%s", cn[p->col_order[j]], j < 4 ? "," : "\n");
    for (i = 0; i < d->n; ++i)
        for (j = 0; j < 5; ++j) {
            int c = p->col_order[j];
            const char *sep = j < 4 ? "," : "\n";
            if (c == 0) gen_put(out, "%d%s", d->trial[i], sep);
            else if (c == 1) gen_put(out, "%d%s", d->spec[i], sep);
            else if (c == 2) gen_put(out, "%.4f%s", d->t[i], sep);
            else if (c == 3) gen_put(out, "%.6f%s", d->F[i], sep);
            else gen_put(out, "%.6f%s", d->u[i], sep);
        }
}

/* Machine export of one specimen (0-based sp): a text preamble, quoted
 * column names and a units row, separator sep (',' ';' '\t'), decimal
 * comma optional, header values with units ("R: 2 mm"), time restarting
 * at 0 per trial, several trials told apart by a "Cycle" column (or one
 * file per trial when trial >= 1: only that trial of the specimen). */
typedef struct gen_export_opts {
    char sep;                  /* ',' ';' or '\t'                             */
    int decimal_comma;         /* 1: 0,123 (sep must not be ',')              */
    int compression_positive;  /* 1: force and extension sign flipped         */
    int trial;                 /* 0: all trials of the specimen, k: only its k-th (1-based) */
} gen_export_opts;

GEN_UNUSED static void gen_put_num(gen_str *out, double v, int prec, int dc)
{
    char b[64], *c;
    snprintf(b, sizeof b, "%.*f", prec, v);
    if (dc) for (c = b; *c; ++c) if (*c == '.') *c = ',';
    gen_put(out, "%s", b);
}

GEN_UNUSED static int gen_write_export(const gen_protocol *p, const gen_dataset *d, int sp, const gen_export_opts *o, gen_str *out)
{
    char sep = o->sep ? o->sep : ';';
    int dc = o->decimal_comma && sep != ',', tr, i, ntr = 0, multi;
    double sg = o->compression_positive ? -1.0 : 1.0;
    char Rtxt[32];
    if (sp < 0 || sp >= p->nspec) return -1;
    for (tr = 0; tr < p->ntrial; ++tr) if (p->plan[tr].specimen == sp) ++ntr;
    if (o->trial < 0 || o->trial > ntr) return -1;
    multi = o->trial == 0 && ntr > 1;
    snprintf(Rtxt, sizeof Rtxt, "%g", p->R);
    if (dc) { char *c; for (c = Rtxt; *c; ++c) if (*c == '.') *c = ','; }
    gen_put(out, "Test Report\nMethod: CFT %s test\nOperator: gen_data\nSample name: CFT-%d\nSpecimen: %d\n",
            p->control == GEN_CTRL_FORCE ? "load-controlled" : "crosshead-controlled", sp + 1, sp + 1);
    gen_put(out, "R: %s mm\nFolds: %d\nGravity: %s\nControl: %s\nSign: %s\n", Rtxt, p->folds,
            gen_gravity_names[p->gravity & 3], p->control == GEN_CTRL_FORCE ? "force" : "displacement",
            o->compression_positive ? "compression positive" : "tension positive");
    gen_put_command(p, sp, o->trial, "Command:", out);
    gen_put(out, "\n");
    if (multi) gen_put(out, "\"Cycle\"%c", sep);
    gen_put(out, "\"Time\"%c\"Extension\"%c\"Load\"\n", sep, sep);
    if (multi) gen_put(out, "\"\"%c", sep);
    gen_put(out, "\"(s)\"%c\"(mm)\"%c\"(N)\"\n", sep, sep);
    {
        int k = 0;
        for (tr = 0; tr < p->ntrial; ++tr) {
            if (p->plan[tr].specimen != sp) continue;
            ++k;
            if (o->trial && k != o->trial) continue;
            for (i = d->trial_start[tr]; i < d->trial_start[tr + 1]; ++i) {
                if (multi) gen_put(out, "%d%c", k, sep);
                gen_put_num(out, d->t[i], 4, dc); gen_put(out, "%c", sep);
                gen_put_num(out, sg * d->u[i], 6, dc); gen_put(out, "%c", sep);
                gen_put_num(out, sg * d->F[i], 6, dc); gen_put(out, "\n");
            }
        }
    }
    return 0;
}

/* the truth the calibration never reads */
GEN_UNUSED static void gen_write_truth(const gen_protocol *p, const gen_dataset *d, gen_str *out)
{
    static const char *const pn[5] = {"k1", "k2", "k3", "l1", "l2"};
    int j, sp, tr;
    double mean[5] = {0, 0, 0, 0, 0};
    gen_put(out, "seed: %llu\ncontrol: %s\neffect: %s\nin_library: %d\nfolds: %d\nR: %g\nspecimens: %d\ntrials_per_specimen: %d\n",
            p->seed, p->control == GEN_CTRL_FORCE ? "force" : "displacement", gen_fx_names[p->effect],
            GEN_FX_IN_LIBRARY(p->effect), p->folds, p->R, p->nspec, p->tps);
    gen_put(out, "gravity: %s\nsampling_hz: %g\nnoise_sd: %g %s\nnoise_phi: %g\nsamples: %d\n", gen_gravity_names[p->gravity & 3],
            p->fs, p->noise_sd, p->control == GEN_CTRL_FORCE ? "mm" : "N", p->noise_phi, d ? d->n : 0);
    gen_put(out, "damping: %g\nfriction: %g\nweight: %g\nrest_offset: %g\ncompliance: %g\ncreep_k: %g\ncreep_tau: %g\nsensor_offset: %g\n",
            p->c, p->Ff, p->W, p->w0, p->C, p->kv, p->tau, p->d0);
    gen_put(out, "drift_rate: %g\ntemp_amp: %g\ntemp_period: %g\ntemp_alpha: %g\ntemp_beta: %g\nstiffening: %g\n", p->drift_rate,
            p->temp_amp, p->temp_period, p->temp_alpha, p->temp_beta, p->kq);
    gen_put(out, "law_nominal:");
    for (j = 0; j < 5; ++j) gen_put(out, " %s=%.6g", pn[j], p->law_nom[j]);
    gen_put(out, "\nscatter_logsd:");
    for (j = 0; j < 5; ++j) gen_put(out, " %s=%.4f", pn[j], p->scatter[j]);
    gen_put(out, "\n");
    for (sp = 0; sp < p->nspec; ++sp) {
        gen_put(out, "specimen %d:", sp + 1);
        for (j = 0; j < 5; ++j) { gen_put(out, " %s=%.6g", pn[j], p->spec_law[sp][j]); mean[j] += p->spec_law[sp][j] / p->nspec; }
        gen_put(out, "\n");
    }
    gen_put(out, "specimen_mean:");
    for (j = 0; j < 5; ++j) gen_put(out, " %s=%.6g", pn[j], mean[j]);
    gen_put(out, "\n");
    for (tr = 0; tr < p->ntrial; ++tr) {
        const gen_trial_plan *pl = &p->plan[tr];
        gen_put(out, "trial %d: specimen=%d kind=%s stop=%s ramp=%s rate=%.4g holds=%d reversals=%d start_F=%.4g",
                tr + 1, pl->specimen + 1, gen_kind_names[pl->kind], gen_stop_names[pl->stop],
                pl->stepwise ? "stepwise" : "continuous", pl->rate, pl->nholds, pl->nrevs, pl->start_F);
        if (d) gen_put(out, " samples=%d instability_sample=%d", d->trial_start[tr + 1] - d->trial_start[tr], d->event[tr]);
        gen_put(out, "\n");
    }
}

#endif /* GEN_DATA_H */
