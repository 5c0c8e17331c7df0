/* calibrate.c - the model-based calibration of mft.h and its effect loop on
 * data files (CFT or MFT), with the report, the JSON and a picture.
 *
 *   cc -std=c99 -O2 -I. examples/calibrate.c -o calibrate -lm
 *   ./calibrate DATA.csv [--json FILE] [--svg FILE [--trial N]] [--quiet]
 *   ./calibrate SPEC1.csv SPEC2.csv ... [--columns t=Time,u=Extension,F=Load]
 *               [--sign compression-positive]   (one file per specimen, a
 *               machine's export: docs/CALIBRATION.md section 1)
 *               [--setup "folds=3,R=2 mm,control=displacement"]   (set-up keys
 *               the files lack or name otherwise; a value here wins)
 *   ./calibrate            (no file: generates out/demo.csv with a hidden effect
 *                           and calibrates it)
 *
 * MFT data (# structure: mft): the laws are calibrated first on CFT data
 * and then held fixed while the MFT built from them is compared with the
 * MFT measurements (and the residual loop runs on that comparison):
 *   ./calibrate MFT.csv --cft CFT.csv [--cft-helic HCFT.csv]
 *   ./calibrate MFT.csv --circ k1,k2,k3,l1,l2 --helic K
 *   ./calibrate --demo-mft   (generates out/mft_demo_cft.csv and out/mft_demo.csv,
 *                             a sensor offset hidden in the MFT data)
 * Without --cft/--circ the circular law is Table S1's; without
 * --cft-helic/--helic the helical law is Table S1's (linear, 1.3 N/mm^2).
 *
 * The model-based fit of the CFT follows the measured history of each
 * trial: force control (u fitted) or `# control: displacement` (F fitted);
 * the MFT comparison follows the measured history the same way (force, or
 * under displacement control the crosshead position with F fitted).
 *
 * --svg FILE draws data vs model before and after the loop for one trial
 * (--trial N, else the trial with held-out rows whose measured channel
 * spans the most): F-u on the left, the residual in the measured channel
 * over time on the right (examples/mft_svg.h). --numbers FILE --tag TAG
 * appends the figures README quotes (examples/cal_docs.h; make docs).
 * A progress line over the fits goes to stderr; --quiet silences it.
 */
#if !defined(_WIN32) && !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L
#endif
#define MFT_IMPLEMENTATION
#define GEN_DATA_NO_MAIN
#include "gen_data.c"
#include "mft_svg.h"
#include "cal_docs.h"

/* write n bytes to path (the folder of a path under out/ is created) */
static int write_file(const char *path, const char *s, size_t n)
{
    FILE *fp;
    if (!strncmp(path, "out/", 4) && !ex_mkdir_p("out")) return 1;
    fp = fopen(path, "wb");
    if (!fp) { fprintf(stderr, "calibrate: cannot write %s\n", path); return 1; }
    fwrite(s, 1, n, fp);
    fclose(fp);
    return 0;
}

/* the JSON report (also on failure: "ok": false and the reason) */
static int write_json(const char *path, const mft_cal_report *rep)
{
    size_t n = mft_cal_report_json(rep, NULL, 0);
    char *buf = (char *)malloc(n + 1);
    int rc;
    if (!buf) return 1;
    mft_cal_report_json(rep, buf, n + 1);
    rc = write_file(path, buf, n);
    free(buf);
    return rc;
}

/* The picture: the trial --trial N (1-based, in file order), else the
 * trial with held-out rows whose measured channel spans the most. */
static int pick_trial(const mft_cal_data *d, const int *ho, int want)
{
    const double *y = d->col[d->control ? MFT_CAL_COL_F : MFT_CAL_COL_U];
    double best = -1.0;
    int tr, i, pick = 0;
    if (want >= 1 && want <= d->ntrial) return want - 1;
    for (tr = 0; tr < d->ntrial; ++tr) {
        double lo = HUGE_VAL, hi = -HUGE_VAL;
        int nho = 0;
        for (i = d->trial_start[tr]; i < d->trial_start[tr + 1]; ++i) { nho += ho[i] != 0; msvg_grow(&lo, &hi, y[i]); }
        if (nho > 0 && hi - lo > best) { best = hi - lo; pick = tr; }
    }
    return pick;
}

/* shade the held-out blocks of rows [a, b) on the time axis */
static void shade_heldout(msvg_plot *p, const double *t, const int *ho, int a, int b)
{
    int i = a;
    while (i < b) {
        int j = i;
        if (!ho[i]) { ++i; continue; }
        while (j + 1 < b && ho[j + 1]) ++j;
        msvg_rect_px(p->g, msvg_X(p, t[i - a]), p->py, msvg_X(p, t[j - a]) - msvg_X(p, t[i - a]) + 1.0, p->ph, "#fff1c2",
                     NULL, 1.0);
        i = j + 1;
    }
}

/* Measured vs model before and after the loop for one trial: F-u on the
 * left (the model follows the measured input: F under force control, u
 * under displacement control), the residual in the measured channel over
 * time on the right, held-out blocks shaded. */
static int write_svg(const char *path, const char *name, const mft_cal_data *d, const mft_cal_report *rep,
                     const mft_cal_opts *opt, int want_trial)
{
    int n = d->n, tr, a, b, i, m, ok = 0, *ho = (int *)malloc(sizeof(int) * (size_t)n), disp = d->control == 1;
    double *buf = (double *)malloc(sizeof(double) * (size_t)n * 9), *p0 = buf, *p1 = buf + n; /* 2n + 7 trial rows */
    const double *F = d->col[MFT_CAL_COL_F], *U = d->col[MFT_CAL_COL_U], *meas = disp ? F : U;
    const char *unit = rep->rms_unit[0] ? rep->rms_unit : "mm";
    double ulo = HUGE_VAL, uhi = -HUGE_VAL, flo = HUGE_VAL, fhi = -HUGE_VAL, tlo = HUGE_VAL, thi = -HUGE_VAL, rlo = HUGE_VAL, rhi = -HUGE_VAL;
    double *x0, *y0, *x1, *y1, *t, *r0, *r1;
    char sub[300], lab[400];
    msvg g;
    msvg_plot pl;
    if (!ho || !buf) goto done;
    if (mft_cal_predict(d, rep, opt, 0, p0, ho) || mft_cal_predict(d, rep, opt, 1, p1, NULL)) goto done;
    tr = pick_trial(d, ho, want_trial);
    a = d->trial_start[tr]; b = d->trial_start[tr + 1]; m = b - a;
    x0 = buf + 2 * n; y0 = x0 + m; x1 = y0 + m; y1 = x1 + m; t = y1 + m; r0 = t + m; r1 = r0 + m;
    for (i = 0; i < m; ++i) {
        int k = a + i;
        x0[i] = disp ? U[k] : p0[k]; y0[i] = disp ? p0[k] : F[k];
        x1[i] = disp ? U[k] : p1[k]; y1[i] = disp ? p1[k] : F[k];
        t[i] = d->col[MFT_CAL_COL_T] ? d->col[MFT_CAL_COL_T][k] : (double)i;
        r0[i] = meas[k] - p0[k]; r1[i] = meas[k] - p1[k];
        msvg_grow(&ulo, &uhi, U[k]); msvg_grow(&ulo, &uhi, x0[i]); msvg_grow(&ulo, &uhi, x1[i]);
        msvg_grow(&flo, &fhi, F[k]); msvg_grow(&flo, &fhi, y0[i]); msvg_grow(&flo, &fhi, y1[i]);
        msvg_grow(&tlo, &thi, t[i]); msvg_grow(&rlo, &rhi, r0[i]); msvg_grow(&rlo, &rhi, r1[i]);
    }
    msvg_grow(&rlo, &rhi, -1.5 * rep->noise_floor); msvg_grow(&rlo, &rhi, 1.5 * rep->noise_floor);
    msvg_nice_range(&ulo, &uhi, 6); msvg_nice_range(&flo, &fhi, 5); msvg_nice_range(&rlo, &rhi, 5);
    if (!msvg_open(&g, path, 1060, 560)) { fprintf(stderr, "calibrate: cannot write %s\n", path); goto done; }
    snprintf(sub, sizeof sub, "held-out RMS %.4g &#8594; %.4g %s, noise floor %.4g %s; effects added:", rep->rms_before,
             rep->rms_after, unit, rep->noise_floor, unit);
    for (i = 0; i < rep->n_added; ++i)
        snprintf(sub + strlen(sub), sizeof sub - strlen(sub), " %s", mft_cal_effect_name(rep->effects_added[i]));
    if (!rep->n_added) snprintf(sub + strlen(sub), sizeof sub - strlen(sub), " none");
    snprintf(lab, sizeof lab, "%.300s: trial %d of %d (specimen %d), %s control", name, tr + 1, d->ntrial,
             d->spec_id[d->trial_spec[tr]], disp ? "displacement" : "force");
    msvg_title(&g, lab, sub);
    /* left: F over u */
    msvg_plot_begin(&pl, &g, 80, 80, 410, 330, ulo, uhi, flo, fhi, "end displacement u [mm]", "end force F [N] (tension +)",
                    disp ? "measured F at the measured u, and the model F" : "measured u at the measured F, and the model u");
    msvg_zero_lines(&pl);
    for (i = 0; i < m; ++i)
        msvg_point(&pl, U[a + i], F[a + i], ho[a + i] ? msvg_mark(MSVG_MARK_CIRCLE, "#222", 2.6) : msvg_mark(MSVG_MARK_DOT, "#9a9a9a", 1.8));
    msvg_curve(&pl, x0, y0, m, msvg_dashed("#d62728", 2.0));
    msvg_curve(&pl, x1, y1, m, msvg_solid("#1f77b4", 1.6));
    pl.legend_at = MSVG_LEGEND_BELOW;
    msvg_legend(&pl, msvg_mark(MSVG_MARK_DOT, "#9a9a9a", 2.2), "fitted rows");
    msvg_legend(&pl, msvg_mark(MSVG_MARK_CIRCLE, "#222", 2.6), "held-out rows");
    msvg_legend(&pl, msvg_dashed("#d62728", 2.0), "baseline");
    msvg_legend(&pl, msvg_solid("#1f77b4", 1.6), "after the loop");
    msvg_plot_end(&pl);
    /* right: residual over time */
    snprintf(lab, sizeof lab, "measured &#8722; model, %s [%s]", disp ? "F" : "u", unit);
    msvg_plot_begin(&pl, &g, 600, 80, 420, 330, tlo, thi, rlo, rhi, d->col[MFT_CAL_COL_T] ? "time t [s]" : "sample", lab,
                    "residual in the measured channel");
    shade_heldout(&pl, t, ho, a, b);
    msvg_hline(&pl, rep->noise_floor, msvg_dotted("#555", 1.2), NULL);
    msvg_hline(&pl, -rep->noise_floor, msvg_dotted("#555", 1.2), NULL);
    msvg_hline(&pl, 0.0, msvg_solid("#222", 1.0), NULL);
    msvg_curve(&pl, t, r0, m, msvg_solid("#d62728", 1.1));
    msvg_curve(&pl, t, r1, m, msvg_solid("#1f77b4", 1.3));
    pl.legend_at = MSVG_LEGEND_BELOW;
    msvg_legend(&pl, msvg_solid("#d62728", 1.6), "baseline");
    msvg_legend(&pl, msvg_solid("#1f77b4", 1.6), "after the loop");
    msvg_legend(&pl, msvg_dotted("#555", 1.2), "&#177; noise floor");
    msvg_legend(&pl, msvg_area("#fff1c2", NULL, 1.0), "held out");
    msvg_plot_end(&pl);
    { /* the verdict, wrapped at spaces into lines of at most 140 characters */
        const char *v = rep->verdict;
        int line = 0, n;
        char head[16];
        while (*v && line < 3) {
            n = (int)strlen(v);
            if (n > 140) {
                n = 140;
                while (n > 40 && v[n] != ' ') --n;
            }
            snprintf(head, sizeof head, "%s", line ? "" : "verdict: ");
            msvg_text(&g, 80, 505 + 16 * line, 12, "start", "#222", "%s%.*s", head, n, v);
            v += n;
            while (*v == ' ') ++v;
            ++line;
        }
    }
    ok = msvg_close(&g);
done:
    free(ho);
    free(buf);
    return ok ? 0 : 1;
}
/* S10 calibration of a CFT file: the final law of its loop (with the
 * effects the CFT data needed removed from it) */
static int calibrate_cft(const char *path, mft_law *law)
{
    mft_cal_data d;
    mft_cal_report rep;
    mft_cal_opts opt = mft_cal_opts_default();
    int rc = mft_cal_load(&d, path, NULL);
    if (rc) {
        fprintf(stderr, "%s:%d: %s\n", path, d.err_line, d.msg);
        return 1;
    }
    if (d.structure != 0) { fprintf(stderr, "%s: --cft needs a CFT data file\n", path); mft_cal_data_free(&d); return 1; }
    rc = mft_cal_run(&d, &opt, &rep);
    if (rc) { fprintf(stderr, "%s: calibration failed: %s\n", path, rep.msg); mft_cal_data_free(&d); return 1; }
    *law = rep.law;
    printf("CFT calibration of %s: %d samples, S10 %s law", path, d.n, rep.s10_trilinear ? "trilinear" : "linear");
    if (rep.n_added) {
        int i;
        printf(", effects added:");
        for (i = 0; i < rep.n_added; ++i) printf(" %s", mft_cal_effect_name(rep.effects_added[i]));
    }
    printf("; held-out RMS %.4g mm (noise %.4g mm)\n  law: k = [", rep.rms_after, rep.noise_floor);
    for (rc = 0; rc < law->nseg; ++rc) printf("%s%.4f", rc ? ", " : "", law->k[rc]);
    printf("] N/mm^2, breakpoints [");
    for (rc = 0; rc + 1 < law->nseg; ++rc) printf("%s%.4f", rc ? ", " : "", law->brk[rc]);
    printf("] mm\n");
    mft_cal_data_free(&d);
    return 0;
}

/* ur and theta of the MFT data against the final model (they are not fitted) */
static void compare_ur_theta(const mft_cal_data *d, const mft_cal_report *rep, const mft_cal_opts *opt)
{
    int tr, i, k, cnt = 0;
    double sr = 0, st = 0, rr = 0, rt = 0;
    mft_cal_mft_model m;
    if (!d->col[MFT_CAL_COL_UR] && !d->col[MFT_CAL_COL_THETA]) return;
    memset(&m, 0, sizeof m);
    m.n_modules = d->modules; m.R = d->R; m.l = d->l; m.beta_deg = d->beta_deg;
    m.circ = opt->mft_circ; m.helic = opt->mft_helic;
    if (m.circ.nseg == 0) mft_law_table_s1_circ(&m.circ);
    if (m.helic.nseg == 0) mft_law_table_s1_helic(&m.helic);
    m.max_dF = opt->mft_max_dF;
    m.control = d->control == 1; /* then the fitted compliance and offset enter the state */
    if (m.control) {
        m.effect[MFT_CAL_P_COMPLIANCE] = rep->effect[MFT_CAL_P_COMPLIANCE];
        m.effect[MFT_CAL_P_SENSOR_OFFSET] = rep->effect[MFT_CAL_P_SENSOR_OFFSET];
    }
    for (tr = 0; tr < d->ntrial; ++tr) {
        int a = d->trial_start[tr], n = d->trial_start[tr + 1] - a;
        double *u = (double *)malloc(sizeof(double) * (size_t)n * 3), *ur = u + n, *th = ur + n;
        char name[32];
        m.force_scale = 1.0;
        snprintf(name, sizeof name, "eta_specimen_%d", d->spec_id[d->trial_spec[tr]]);
        for (k = 0; k < rep->np; ++k) if (!strcmp(rep->pname[k], name)) m.force_scale = exp(rep->pval[k]);
        m.F_meas = m.control ? d->col[MFT_CAL_COL_F] + a : NULL;
        if (u && mft_cal_mft_simulate(&m, n, d->col[m.control ? MFT_CAL_COL_U : MFT_CAL_COL_F] + a, u, ur, th,
                                      NULL) == MFT_OK)
            for (i = 0; i < n; ++i) {
                if (d->col[MFT_CAL_COL_UR]) { double e = d->col[MFT_CAL_COL_UR][a + i] - ur[i]; sr += e * e; rr += ur[i] * ur[i]; }
                if (d->col[MFT_CAL_COL_THETA]) { double e = d->col[MFT_CAL_COL_THETA][a + i] - th[i]; st += e * e; rt += th[i] * th[i]; }
                ++cnt;
            }
        free(u);
    }
    if (!cnt) return;
    printf("MFT outputs not fitted (final model, all trials):");
    if (d->col[MFT_CAL_COL_UR]) printf(" ur RMS error %.4g mm (RMS ur %.4g mm);", sqrt(sr / cnt), sqrt(rr / cnt));
    if (d->col[MFT_CAL_COL_THETA]) printf(" theta RMS error %.4g rad (RMS theta %.4g rad)", sqrt(st / cnt), sqrt(rt / cnt));
    printf("\n");
}

static int parse_list(const char *s, double *v, int max)
{
    int n = 0;
    char *end;
    while (n < max) {
        v[n++] = strtod(s, &end);
        if (end == s) return -1;
        if (*end != ',') break;
        s = end + 1;
    }
    return n;
}

/* the numbers README quotes (examples/cal_docs.h), appended to path */
static int write_numbers(const char *path, const char *tag, const mft_cal_report *rep, int rc)
{
    char buf[4096];
    size_t n = cal_docs_lines(tag, rep, rc, buf, sizeof buf);
    FILE *fp = fopen(path, "ab");
    if (!fp) { fprintf(stderr, "calibrate: cannot append to %s\n", path); return 1; }
    fwrite(buf, 1, n, fp);
    return fclose(fp) != 0;
}

static int usage(FILE *f, int rc)
{
    fprintf(f, "usage: calibrate [DATA.csv ...] [--json FILE] [--svg FILE [--trial N]] [--quiet]\n"
               "                 [--columns t=Time,u=Extension,F=Load] [--sign compression-positive]\n"
               "                 [--setup \"folds=3,R=2 mm,control=displacement\"]\n"
               "                 [--cft CFT.csv] [--cft-helic HCFT.csv] [--circ k1,k2,k3,l1,l2] [--helic K]\n"
               "                 [--huber C]   (pseudo-Huber constant in noise SDs, default 3)\n"
               "                 [--numbers FILE --tag TAG]   (append the figures README quotes)\n"
               "       calibrate --demo-mft [--json FILE] [--svg FILE]\n");
    return rc;
}

/* generate the data of --demo-mft (laws from a clean CFT set, a sensor
 * offset hidden in the MFT set) */
static int make_demo_mft(void)
{
    gen_config c = gen_default(), m = gen_default();
    char *csv, *truth;
    int rc;
    c.specimens = 3;
    c.seed = 77;
    m.structure = 1;
    m.effect = "sensor_offset";
    m.specimens = 3;
    m.trials = 2;
    m.Fmax = 1.6;
    m.Fmin = -0.15;
    m.seed = 78;
    printf("--demo-mft: generating out/mft_demo_cft.csv (clean CFT, 3 specimens x 3 rates) and out/mft_demo.csv\n"
           "(3-module MFT, 3 specimens x 2 trials, a hidden effect: truth in out/mft_demo_truth.txt)\n\n");
    if (gen_make(&c, &csv, &truth)) return 1;
    rc = write_file("out/mft_demo_cft.csv", csv, strlen(csv));
    free(csv);
    free(truth);
    if (rc || gen_make_mft(&m, &csv, &truth)) return 1;
    rc = write_file("out/mft_demo.csv", csv, strlen(csv)) || write_file("out/mft_demo_truth.txt", truth, strlen(truth));
    free(csv);
    free(truth);
    return rc;
}

/* no data file: a friction demo in out/demo.csv */
static int make_demo(void)
{
    gen_config c = gen_default();
    char *csv, *truth;
    int rc;
    c.effect = "friction";
    c.specimens = 6;
    c.seed = 2026;
    printf("no data file given: generating out/demo.csv (6 specimens x 3 rates, hidden effect in out/demo_truth.txt)\n"
           "usage: calibrate DATA.csv [--json FILE] [--svg FILE]\n\n");
    if (gen_make(&c, &csv, &truth)) return 1;
    rc = write_file("out/demo.csv", csv, strlen(csv)) || write_file("out/demo_truth.txt", truth, strlen(truth));
    free(csv);
    free(truth);
    return rc;
}

int main(int argc, char **argv)
{
    const char *json = NULL, *svg = NULL, *numbers = NULL, *tag = "cal";
    mft_cal_data d;
    mft_cal_report rep;
    mft_cal_opts opt = mft_cal_opts_default();
    char *buf;
    size_t n;
    int i, rc, demo_mft = 0, trial = 0, quiet = 0;
    const char *cft = NULL, *cft_helic = NULL;
    const char *paths[256]; /* several data files (one per specimen) read as one set */
    int npath = 0;
    mft_cal_read_opts ro;
    ex_progress pr;
    memset(&ro, 0, sizeof ro);
    for (i = 1; i < argc; ++i)
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) return usage(stdout, 0);
    for (i = 1; i < argc; ++i) {
        double v[5];
        if (!strcmp(argv[i], "--json") && i + 1 < argc) json = argv[++i];
        else if (!strcmp(argv[i], "--svg") && i + 1 < argc) svg = argv[++i];
        else if (!strcmp(argv[i], "--trial") && i + 1 < argc) trial = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--numbers") && i + 1 < argc) numbers = argv[++i];
        else if (!strcmp(argv[i], "--tag") && i + 1 < argc) tag = argv[++i];
        else if (!strcmp(argv[i], "--quiet")) quiet = 1;
        else if (!strcmp(argv[i], "--huber") && i + 1 < argc) opt.huber = atof(argv[++i]);
        else if (!strcmp(argv[i], "--cft") && i + 1 < argc) cft = argv[++i];
        else if (!strcmp(argv[i], "--cft-helic") && i + 1 < argc) cft_helic = argv[++i];
        else if (!strcmp(argv[i], "--demo-mft")) demo_mft = 1;
        else if (!strcmp(argv[i], "--columns") && i + 1 < argc) ro.columns = argv[++i];
        else if (!strcmp(argv[i], "--sign") && i + 1 < argc) ro.sign = argv[++i];
        else if (!strcmp(argv[i], "--setup") && i + 1 < argc) ro.setup = argv[++i];
        else if (!strcmp(argv[i], "--circ") && i + 1 < argc && parse_list(argv[i + 1], v, 5) == 5) {
            double b[2] = {v[3], v[4]};
            ++i;
            if (mft_law_trilinear(&opt.mft_circ, v, b)) { fprintf(stderr, "calibrate: --circ: invalid law\n"); return 2; }
        } else if (!strcmp(argv[i], "--helic") && i + 1 < argc && parse_list(argv[i + 1], v, 1) == 1) {
            ++i;
            if (mft_law_linear(&opt.mft_helic, v[0])) { fprintf(stderr, "calibrate: --helic: invalid law\n"); return 2; }
        } else if (argv[i][0] == '-') {
            int takes = !strcmp(argv[i], "--json") || !strcmp(argv[i], "--svg") || !strcmp(argv[i], "--trial") ||
                        !strcmp(argv[i], "--numbers") || !strcmp(argv[i], "--tag") || !strcmp(argv[i], "--cft") ||
                        !strcmp(argv[i], "--cft-helic") || !strcmp(argv[i], "--columns") ||
                        !strcmp(argv[i], "--sign") || !strcmp(argv[i], "--setup") || !strcmp(argv[i], "--circ") ||
                        !strcmp(argv[i], "--helic");
            if (takes && i + 1 >= argc) fprintf(stderr, "calibrate: %s needs a value\n", argv[i]);
            else if (takes) fprintf(stderr, "calibrate: %s: bad value '%s'\n", argv[i], argv[i + 1]);
            else fprintf(stderr, "calibrate: unknown option %s\n", argv[i]);
            return usage(stderr, 2);
        }
        else if (npath < (int)(sizeof paths / sizeof paths[0])) paths[npath++] = argv[i];
        else { fprintf(stderr, "calibrate: more than %d data files\n", (int)(sizeof paths / sizeof paths[0])); return 2; }
    }
    if (demo_mft) {
        if (make_demo_mft()) return 1;
        paths[0] = "out/mft_demo.csv";
        npath = 1;
        cft = "out/mft_demo_cft.csv";
    }
    if (npath == 0) {
        if (make_demo()) return 1;
        paths[npath++] = "out/demo.csv";
    }
    /* one progress line over the fits (each takes from a fraction of a second to a minute) */
    ex_progress_begin(&pr, "calibrate: fits", 1 + (cft != NULL) + (cft_helic != NULL), quiet);
    if (cft && calibrate_cft(cft, &opt.mft_circ)) return 1;
    ex_progress_step(&pr, cft != NULL);
    if (cft_helic) {
        mft_law hl;
        if (calibrate_cft(cft_helic, &hl)) return 1;
        if (mft_law_linear(&opt.mft_helic, hl.k[0])) return 1; /* the helical fold is linear */
        ex_progress_step(&pr, 2);
    }
    rc = mft_cal_load_files(&d, npath, paths, &ro, NULL);
    if (rc) {
        const char *bad = d.err_file >= 0 && d.err_file < npath ? paths[d.err_file] : "calibrate";
        if (rc == MFT_ERR_PARSE && d.err_field > 0) fprintf(stderr, "%s:%d: field %d: %s\n", bad, d.err_line, d.err_field, d.msg);
        else if (rc == MFT_ERR_PARSE) fprintf(stderr, "%s:%d: %s\n", bad, d.err_line, d.msg);
        else fprintf(stderr, "%s: %s\n", bad, d.msg[0] ? d.msg : mft_result_string(rc));
        if (json) { /* the JSON report is written on failure too, with the reason */
            memset(&rep, 0, sizeof rep);
            snprintf(rep.msg, sizeof rep.msg, "%.100s:%d: %.180s", bad, d.err_line, d.msg[0] ? d.msg : mft_result_string(rc));
            write_json(json, &rep);
        }
        return 1;
    }
    if (d.structure == 1 && !cft && opt.mft_circ.nseg == 0)
        printf("note: MFT data without --cft or --circ: the circular law is Table S1's\n");
    rc = mft_cal_run(&d, &opt, &rep);
    ex_progress_step(&pr, pr.total);
    ex_progress_end(&pr);
    n = mft_cal_report_text(&rep, &d, NULL, 0);
    buf = (char *)malloc(n + 1);
    mft_cal_report_text(&rep, &d, buf, n + 1);
    fputs(buf, stdout);
    free(buf);
    if (!rc && rep.is_mft) compare_ur_theta(&d, &rep, &opt);
    if (json && write_json(json, &rep) == 0) printf("json report: %s\n", json);
    if (numbers && write_numbers(numbers, tag, &rep, rc) == 0) printf("numbers: %s (%s_*)\n", numbers, tag);
    if (rc) {
        fprintf(stderr, "calibrate: %s\n", rep.msg[0] ? rep.msg : mft_result_string(rc));
        mft_cal_data_free(&d);
        return 1;
    }
    if (svg) {
        char name[300];
        snprintf(name, sizeof name, npath > 1 ? "%.200s and %d more files" : "%.200s", paths[0], npath - 1);
        rc = write_svg(svg, name, &d, &rep, &opt, trial);
        if (!rc) printf("picture: %s\n", svg);
    }
    mft_cal_data_free(&d);
    return rc;
}
