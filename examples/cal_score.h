/* cal_score.h - score one run of the calibration loop of mft.h against the
 * truth of a gen_data draw (examples/gen_data.h). Shared by the test
 * matrix (tests/test_cal_matrix.c) and the sweep (examples/calib_sweep.c).
 *
 * A case passes when every criterion that applies to its hidden effect
 * holds:
 *   library effect  the effect is among those added or in the fitted
 *                   model, or in a group the report calls indistinguishable;
 *   clean data      nothing added and nothing left unexplained;
 *   outside effect  reported as unexplained;
 *   library / clean held-out rms_after <= 1.2 x the true noise SD of the
 *                   measured channel (u under force control, F under
 *                   displacement control);
 *   library / clean each identified law value of the report's median over
 *                   specimens (k1 k2 k3 l1 l2) within 3 SD of the median of
 *                   the drawn specimens, the SD being the report's
 *                   uncertainty of that median from the fit covariance
 *                   (spec_se; the spread over specimens does not enter: the
 *                   truth is the median of the same specimens); when k1 or
 *                   k3 is not identified, w_open (and f1, f2 without
 *                   friction or gravity in the model) within 3 of their
 *                   reported SD of the mean specimen; with one specimen,
 *                   the law values it names within 3 of their reported SD.
 *                   A value the report does not call measured (pstate not
 *                   MFT_CAL_SD_OK: held fixed by the fit, a snap force the
 *                   trials only bound, no residual moves it; its SD is
 *                   NaN) or names in not_identified is not judged: it has
 *                   no SD to judge it against. A zero or infinite SD the
 *                   report calls measured fails.
 */
#ifndef CAL_SCORE_H
#define CAL_SCORE_H
#include "gen_data.h"
#include <time.h>

typedef struct cal_score {
    int    ran;                /* mft_cal_run returned MFT_OK               */
    int    rc;
    char   msg[400];
    int    n_added, first;     /* effects added, the first one (-1 none)    */
    int    ngroup;             /* tie groups reported                       */
    int    named;              /* library effect named (or tied with one named) */
    int    clean_ok;           /* clean data: nothing added, nothing unexplained */
    int    unexplained;
    double rms_after, noise, ratio;
    char   unit[8];            /* the report's rms_unit                     */
    double law_z;              /* largest |estimate - truth| / SD over named law parameters */
    int    nlawp;              /* law parameters compared                   */
    int    law_ok, rms_ok;
    int    pass;
    double secs;               /* CPU seconds of parse + run                */
} cal_score;

static double cal__median(double *v, int n)
{
    int i, j;
    for (i = 1; i < n; ++i)
        for (j = i; j > 0 && v[j] < v[j - 1]; --j) { double t = v[j]; v[j] = v[j - 1]; v[j - 1] = t; }
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* truth value of a named law parameter: mean (mean = 1) or median over
 * specimens of the parameter computed per specimen; returns 0 if the name
 * is not a law parameter */
static int cal__law_truth(const gen_protocol *p, const char *name, double *out, int mean)
{
    double v[GEN_MAX_SPEC];
    int sp;
    for (sp = 0; sp < p->nspec; ++sp) {
        const double *q = p->spec_law[sp];
        double f1 = q[0] * q[3], f2 = f1 + q[1] * (q[4] - q[3]);
        if (!strcmp(name, "k1")) v[sp] = q[0];
        else if (!strcmp(name, "k2")) v[sp] = q[1];
        else if (!strcmp(name, "k3")) v[sp] = q[2];
        else if (!strcmp(name, "l1")) v[sp] = q[3];
        else if (!strcmp(name, "l2")) v[sp] = q[4];
        else if (!strcmp(name, "f1")) v[sp] = f1;
        else if (!strcmp(name, "f2")) v[sp] = f2;
        else if (!strcmp(name, "w_open")) v[sp] = q[4] - f2 / q[2];
        else return 0;
    }
    if (mean) {
        double m = 0.0;
        for (sp = 0; sp < p->nspec; ++sp) m += v[sp] / p->nspec;
        *out = m;
    } else
        *out = cal__median(v, p->nspec);
    return 1;
}

/* does the report say the effect's parameter cannot be told from the law
 * ("... and compliance_C separately" in not_identified: the data fix only
 * a combination of the two, so the effect is named as possible, with the
 * experiment that would separate it)? */
static int cal__named_unidentified(const mft_cal_report *rep, int effect)
{
    const char *name = mft_cal_effect_name(effect), *s = rep->not_identified;
    size_t L = strlen(name);
    while ((s = strstr(s, name)) != NULL) {
        const char *w = s + L;
        s = w;
        if (*w != '_') continue;
        while (*w && *w != ' ' && *w != ',' && *w != ';') ++w;
        if (!strncmp(w, " separately", 11)) return 1;
    }
    return 0;
}

/* is the effect named: added, in the fitted model, or in a group the
 * report calls indistinguishable (the group then stands for its members) */
static int cal__named(const mft_cal_report *rep, int effect)
{
    int i, g;
    for (i = 0; i < rep->n_added; ++i) if (rep->effects_added[i] == effect) return 1;
    for (i = 0; i < rep->n_model; ++i) if (rep->model_effects[i] == effect) return 1;
    for (g = 0; g < rep->ngroup; ++g)
        for (i = 0; i < rep->group[g].n; ++i) if (rep->group[g].effect[i] == effect) return 1;
    return cal__named_unidentified(rep, effect);
}

/* anything attributed to an effect (clean data must have none) */
static int cal__anything_added(const mft_cal_report *rep)
{
    return rep->n_added > 0 || rep->n_model > 0 || rep->ngroup > 0;
}

GEN_UNUSED static int cal_score_case(const gen_protocol *p, const gen_dataset *ds, const mft_cal_opts *opt,
                                     cal_score *sc, mft_cal_report *rep_out)
{
    gen_str s = {NULL, 0, 0};
    mft_cal_data d;
    mft_cal_report rep;
    clock_t t0 = clock();
    int i;
    memset(sc, 0, sizeof *sc);
    sc->first = -1;
    sc->noise = p->noise_sd;
    gen_write_csv(p, ds, &s);
    sc->rc = mft_cal_parse(&d, s.s, s.len, NULL);
    free(s.s);
    if (sc->rc != MFT_OK) {
        snprintf(sc->msg, sizeof sc->msg, "parse: line %d: %s", d.err_line, d.msg);
        sc->secs = (double)(clock() - t0) / CLOCKS_PER_SEC;
        return sc->rc;
    }
    memset(&rep, 0, sizeof rep);
    sc->rc = mft_cal_run(&d, opt, &rep);
    mft_cal_data_free(&d);
    sc->secs = (double)(clock() - t0) / CLOCKS_PER_SEC;
    if (rep_out) *rep_out = rep;
    if (sc->rc != MFT_OK) {
        snprintf(sc->msg, sizeof sc->msg, "run: %.230s", rep.msg);
        return sc->rc;
    }
    sc->ran = 1;
    snprintf(sc->unit, sizeof sc->unit, "%s", rep.rms_unit);
    sc->n_added = rep.n_added > rep.n_model ? rep.n_added : rep.n_model;
    sc->first = rep.n_added > 0 ? rep.effects_added[0] : rep.n_model > 0 ? rep.model_effects[0] : -1;
    sc->ngroup = rep.ngroup;
    sc->unexplained = rep.unexplained;
    sc->rms_after = rep.rms_after;
    sc->ratio = p->noise_sd > 0 ? rep.rms_after / p->noise_sd : 0.0;
    sc->rms_ok = sc->ratio <= 1.2;
    sc->named = GEN_FX_IN_LIBRARY(p->effect) && cal__named(&rep, p->effect);
    sc->clean_ok = !cal__anything_added(&rep) && !rep.unexplained;
    /* the law: the median over specimens the report gives (spec_p), against
     * the median of the drawn specimens, in units of the report's SD of
     * that median (spec_se, from the fit covariance); a value the report
     * lists as not identified is skipped. With one specimen (or no
     * summary): the law values it names within their reported SD. */
    if (rep.spec_n >= 2) {
        static const char *const ln[5] = {"k1", "k2", "k3", "l1", "l2"};
        int k, skipped = 0, apparent = 0;
        for (k = 0; k < 5; ++k) {
            double tv, sd = rep.spec_se[k], z;
            if (strstr(rep.not_identified, ln[k])) { skipped += k == 0 || k == 2; continue; }
            cal__law_truth(p, ln[k], &tv, 0);
            /* a zero or infinite SD the report does not call "not
             * identified" is no uncertainty: it fails */
            z = sd > 0.0 && sd < HUGE_VAL ? fabs(rep.spec_p[k] - tv) / sd : 1e9;
            if (z > sc->law_z) sc->law_z = z;
            sc->nlawp++;
        }
        /* stiffnesses the data cannot fix: the values they do fix (the
         * population snap forces and open rest length, the mean specimen,
         * against the mean of the drawn specimens) are judged instead */
        for (i = 0; i < rep.np; ++i) /* with these, f1 and f2 are apparent snap forces, not the law's */
            if (!strncmp(rep.pname[i], "friction", 8) || !strncmp(rep.pname[i], "gravity", 7)) apparent = 1;
        for (i = 0; skipped && i < rep.np; ++i) {
            double tv, z;
            if (strcmp(rep.pname[i], "w_open") && (apparent || (strcmp(rep.pname[i], "f1") && strcmp(rep.pname[i], "f2"))))
                continue;
            if (rep.pstate[i] != MFT_CAL_SD_OK || strstr(rep.not_identified, rep.pname[i]) ||
                !cal__law_truth(p, rep.pname[i], &tv, 1))
                continue;
            z = rep.psd[i] > 0.0 && rep.psd[i] < HUGE_VAL ? fabs(rep.pval[i] - tv) / rep.psd[i] : 1e9;
            if (z > sc->law_z) sc->law_z = z;
            sc->nlawp++;
        }
    } else
        for (i = 0; i < rep.np; ++i) {
            double tv, z;
            if (!cal__law_truth(p, rep.pname[i], &tv, 1)) continue;
            if (rep.pstate[i] != MFT_CAL_SD_OK || strstr(rep.not_identified, rep.pname[i])) continue;
            z = rep.psd[i] > 0.0 && rep.psd[i] < HUGE_VAL ? fabs(rep.pval[i] - tv) / rep.psd[i] : 1e9;
            if (z > sc->law_z) sc->law_z = z;
            sc->nlawp++;
        }
    sc->law_ok = sc->nlawp > 0 && sc->law_z <= 3.0;
    if (GEN_FX_IN_LIBRARY(p->effect)) sc->pass = sc->named && sc->rms_ok && sc->law_ok;
    else if (p->effect == GEN_FX_NONE) sc->pass = sc->clean_ok && sc->rms_ok && sc->law_ok;
    else sc->pass = sc->unexplained;
    return MFT_OK;
}

/* one line describing a case */
GEN_UNUSED static void cal_score_line(const gen_protocol *p, const cal_score *sc, char *buf, size_t cap)
{
    if (!sc->ran) {
        snprintf(buf, cap, "seed %llu %s %-13s FAILED rc %d: %s", p->seed, p->control ? "disp " : "force",
                 gen_fx_names[p->effect], sc->rc, sc->msg);
        return;
    }
    snprintf(buf, cap, "seed %llu %s %-13s %s first=%s added=%d groups=%d unexpl=%d rms/noise=%.2f law_z=%.2f(%d) %.1fs",
             p->seed, p->control ? "disp " : "force", gen_fx_names[p->effect], sc->pass ? "pass" : "FAIL",
             sc->first >= 0 ? mft_cal_effect_name(sc->first) : "-", sc->n_added, sc->ngroup, sc->unexplained, sc->ratio,
             sc->law_z, sc->nlawp, sc->secs);
}
#endif /* CAL_SCORE_H */
