/* gen_data.c - simulated Circular Folded Tube experiments for the
 * calibration loop of mft.h (issue 4).
 *
 *   cc -std=c99 -O2 -I. examples/gen_data.c -o gen_data -lm
 *   ./gen_data --effect friction --out data.csv --truth truth.txt
 *
 * Writes a data file in the format mft_cal_parse reads, with specimen
 * scatter (a force scale per specimen), coloured (AR(1)) measurement noise,
 * three loading rates, small load reversals within each branch, and at most
 * one hidden effect that the data file does NOT declare; the truth goes to
 * a separate file the calibration never reads.
 *
 * The simulator here is independent of the library's: 64 implicit substeps
 * per sample interval (the fit uses 1 when rate-independent, 4..64 when
 * not), Coulomb friction as a set-valued force (the library uses a play
 * operator), creep with the exact exponential update (the library uses
 * implicit Euler), a small numerical viscosity that makes every substep a
 * monotone root problem solved by safeguarded Newton (the library marches
 * branch by branch), so snaps are resolved dynamically within a sample.
 *
 * Effects: none, damping, friction, gravity, rest_offset, compliance, creep,
 * sensor_offset, and two outside the candidate list: stiffening (a
 * quadratic term on the open branch) and periodic (a sinusoidal
 * displacement disturbance).
 *
 * --structure mft: MFT experiments simulated with the core (gen_make_mft).
 *
 * Define GEN_DATA_NO_MAIN to include this file as a library (the tests do).
 */
#ifndef GEN_DATA_NO_MAIN
#define MFT_IMPLEMENTATION
#endif
#include "mft.h"
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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

static gen_config gen_default(void)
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

static const char *const gen_effect_names[] = {"damping", "friction", "gravity", "rest_offset",
                                                "compliance", "creep", "sensor_offset", "none",
                                                "stiffening", "periodic"};
static const double gen_effect_default[] = {3.0, 0.3, 0.1, 0.06, 0.15, 0.3, 0.15, 0.0, 1.5, 0.05};

static int gen_effect_index(const char *name)
{
    int i;
    for (i = 0; i < 10; ++i)
        if (strcmp(name, gen_effect_names[i]) == 0) return i;
    return -1;
}

/* ---- a growing string ---- */
typedef struct gen_str { char *s; size_t len, cap; } gen_str;
static void gen_put(gen_str *b, const char *fmt, ...)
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
static double gen_uniform(unsigned long long *s)
{
    *s ^= *s >> 12; *s ^= *s << 25; *s ^= *s >> 27;
    return ((double)((*s * 2685821657736338717ULL) >> 11) + 0.5) / 9007199254740992.0;
}
static double gen_normal(unsigned long long *s)
{
    double a = gen_uniform(s), b = gen_uniform(s);
    return sqrt(-2.0 * log(a)) * cos(2.0 * 3.14159265358979323846 * b);
}

/* fold force [N] and its slope: S f(x) (+ stiffening S kq max(0, x - l2)^2) */
static double gen_force(const mft_law *law, double S, double kq, double x, double *slope)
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
static double gen_root(const mft_law *law, double S, double kq, double w0, double A, double wn, double B)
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
static int gen_levels(const gen_config *c, double *lv, int cap)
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
static int gen_make(const gen_config *c, char **csv, char **truth)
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
#if defined(__GNUC__) || defined(__clang__)
__attribute__((unused)) /* used by main and the tests, not by every includer */
#endif
static int gen_make_mft(const gen_config *c, char **csv, char **truth)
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

#ifndef GEN_DATA_NO_MAIN
static int gen_write(const char *path, const char *s)
{
    FILE *fp = path ? fopen(path, "wb") : stdout;
    if (!fp) { fprintf(stderr, "gen_data: cannot write %s\n", path); return 1; }
    fputs(s, fp);
    if (path) fclose(fp);
    return 0;
}

int main(int argc, char **argv)
{
    gen_config c = gen_default();
    const char *out = NULL, *truth = "truth.txt";
    char *csv = NULL, *tr = NULL;
    int i, rc, fmin_set = 0, fmax_set = 0;
    for (i = 1; i < argc; ++i) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--declare-noise")) { c.declare_noise = 1; continue; }
        if (!v) { fprintf(stderr, "gen_data: %s needs a value\n", a); return 2; }
        if (!strcmp(a, "--effect")) c.effect = v;
        else if (!strcmp(a, "--amp")) c.amp = atof(v);
        else if (!strcmp(a, "--tau")) c.tau = atof(v);
        else if (!strcmp(a, "--seed")) c.seed = strtoull(v, NULL, 10);
        else if (!strcmp(a, "--specimens")) c.specimens = atoi(v);
        else if (!strcmp(a, "--trials")) c.trials = atoi(v);
        else if (!strcmp(a, "--folds")) c.folds = atoi(v);
        else if (!strcmp(a, "--noise")) c.noise_sd = atof(v);
        else if (!strcmp(a, "--scatter")) c.scatter = atof(v);
        else if (!strcmp(a, "--gravity")) c.gravity = atoi(v);
        else if (!strcmp(a, "--dF")) c.dF = atof(v);
        else if (!strcmp(a, "--Fmin")) { c.Fmin = atof(v); fmin_set = 1; }
        else if (!strcmp(a, "--Fmax")) { c.Fmax = atof(v); fmax_set = 1; }
        else if (!strcmp(a, "--out")) out = v;
        else if (!strcmp(a, "--truth")) truth = v;
        else if (!strcmp(a, "--modules")) c.modules = atoi(v);
        else if (!strcmp(a, "--l")) c.l = atof(v);
        else if (!strcmp(a, "--beta")) c.beta_deg = atof(v);
        else if (!strcmp(a, "--R")) c.R = atof(v);
        else if (!strcmp(a, "--samples")) c.samples_per_step = atoi(v);
        else if (!strcmp(a, "--structure")) {
            if (!strcmp(v, "cft")) c.structure = 0;
            else if (!strcmp(v, "mft")) c.structure = 1;
            else { fprintf(stderr, "gen_data: --structure cft or mft\n"); return 2; }
        } else {
            fprintf(stderr,
                    "usage: gen_data [--effect none|damping|friction|gravity|rest_offset|compliance|creep|sensor_offset|stiffening|periodic]\n"
                    "                [--amp X] [--tau S] [--seed N] [--specimens J] [--trials T] [--folds N]\n"
                    "                [--noise SD] [--scatter S] [--gravity 0..3] [--dF N] [--Fmin N] [--Fmax N]\n"
                    "                [--declare-noise] [--out FILE] [--truth FILE]\n"
                    "                [--structure cft|mft] [--modules N] [--R mm] [--l mm] [--beta deg] [--samples K]\n"
                    "  mft: effects none, compliance, sensor_offset, periodic; defaults 3 modules, Fmax 1.6, Fmin -0.15 N\n");
            return 2;
        }
        ++i;
    }
    if (c.specimens < 1 || c.trials < 1 || c.folds < 1 || c.folds > MFT_CAL_MAX_FOLDS) {
        fprintf(stderr, "gen_data: need specimens, trials >= 1 and folds in 1..%d\n", MFT_CAL_MAX_FOLDS);
        return 2;
    }
    if (c.structure == 1) {
        if (!fmax_set) c.Fmax = 1.6;
        if (!fmin_set) c.Fmin = -0.15;
        rc = gen_make_mft(&c, &csv, &tr);
        if (rc) { fprintf(stderr, "gen_data: effect '%s' not generated for an MFT (none, compliance, sensor_offset, periodic) or the MFT solve failed (%d)\n", c.effect, rc); return 2; }
    } else {
        rc = gen_make(&c, &csv, &tr);
        if (rc) { fprintf(stderr, "gen_data: unknown effect '%s'\n", c.effect); return 2; }
    }
    rc = gen_write(out, csv) | gen_write(truth, tr);
    free(csv);
    free(tr);
    return rc;
}
#endif
