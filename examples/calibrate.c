/* calibrate.c - run the S10 calibration and the residual loop of mft.h on a
 * data file and print the report.
 *
 *   cc -std=c99 -O2 -I. examples/calibrate.c -o calibrate -lm
 *   ./calibrate DATA.csv [--json FILE] [--svg FILE]
 *   ./calibrate SPEC1.csv SPEC2.csv ... [--columns t=Time,u=Extension,F=Load]
 *               [--sign compression-positive]   (one file per specimen, a
 *               machine's export: docs/CALIBRATION.md section 1)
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
 * --svg writes measured vs model (before and after the loop) for the first
 * held-out trial: force-displacement on the left, residual over time on
 * the right.
 */
#if !defined(_WIN32) && !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L
#endif
#ifdef _WIN32
#include <direct.h>
#define ex_mkdir(p) _mkdir(p)
#else
#include <sys/stat.h>
#define ex_mkdir(p) mkdir((p), 0777)
#endif
#define MFT_IMPLEMENTATION
#define GEN_DATA_NO_MAIN
#include "gen_data.c"

static int write_file(const char *path, const char *s, size_t n)
{
    FILE *fp;
    if (!strncmp(path, "out/", 4)) (void)ex_mkdir("out"); /* demo files go to out/ */
    fp = fopen(path, "wb");
    if (!fp) { fprintf(stderr, "calibrate: cannot write %s\n", path); return 1; }
    fwrite(s, 1, n, fp);
    fclose(fp);
    return 0;
}

static void svg_poly(FILE *fp, const double *x, const double *y, int n, double x0, double x1, double y0, double y1,
                     double ox, double oy, double w, double h, const char *style)
{
    int i;
    fprintf(fp, "<polyline fill=\"none\" style=\"%s\" points=\"", style);
    for (i = 0; i < n; ++i)
        fprintf(fp, "%.1f,%.1f ", ox + (x[i] - x0) / (x1 - x0) * w, oy + h - (y[i] - y0) / (y1 - y0) * h);
    fprintf(fp, "\"/>\n");
}

static void svg_axes(FILE *fp, double ox, double oy, double w, double h, double x0, double x1, double y0,
                     double y1, const char *xl, const char *yl, const char *title)
{
    fprintf(fp, "<rect x=\"%.0f\" y=\"%.0f\" width=\"%.0f\" height=\"%.0f\" fill=\"white\" stroke=\"black\"/>\n", ox, oy, w, h);
    fprintf(fp, "<text x=\"%.0f\" y=\"%.0f\" font-size=\"14\" text-anchor=\"middle\">%s</text>\n", ox + w / 2, oy - 8, title);
    fprintf(fp, "<text x=\"%.0f\" y=\"%.0f\" font-size=\"12\" text-anchor=\"middle\">%s</text>\n", ox + w / 2, oy + h + 32, xl);
    fprintf(fp, "<text x=\"%.0f\" y=\"%.0f\" font-size=\"12\" text-anchor=\"middle\" transform=\"rotate(-90 %.0f %.0f)\">%s</text>\n",
            ox - 42, oy + h / 2, ox - 42, oy + h / 2, yl);
    fprintf(fp, "<text x=\"%.0f\" y=\"%.0f\" font-size=\"11\" text-anchor=\"start\">%.3g</text>\n", ox, oy + h + 15, x0);
    fprintf(fp, "<text x=\"%.0f\" y=\"%.0f\" font-size=\"11\" text-anchor=\"end\">%.3g</text>\n", ox + w, oy + h + 15, x1);
    fprintf(fp, "<text x=\"%.0f\" y=\"%.0f\" font-size=\"11\" text-anchor=\"end\">%.3g</text>\n", ox - 4, oy + h, y0);
    fprintf(fp, "<text x=\"%.0f\" y=\"%.0f\" font-size=\"11\" text-anchor=\"end\">%.3g</text>\n", ox - 4, oy + 10, y1);
    if (y0 < 0 && y1 > 0)
        fprintf(fp, "<line x1=\"%.0f\" x2=\"%.0f\" y1=\"%.1f\" y2=\"%.1f\" stroke=\"#aaa\"/>\n", ox, ox + w,
                oy + h - (0 - y0) / (y1 - y0) * h, oy + h - (0 - y0) / (y1 - y0) * h);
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

static int write_svg(const char *path, const mft_cal_data *d, const mft_cal_report *rep, const mft_cal_options *opt)
{
    int n = d->n, tr, a = 0, b = 0, i, *ho = (int *)malloc(sizeof(int) * (size_t)n);
    double *u0 = (double *)malloc(sizeof(double) * (size_t)n * 4), *u1 = u0 + n, *r0 = u1 + n, *r1 = r0 + n;
    double f0 = 1e300, f1 = -1e300, y0 = 1e300, y1 = -1e300, t0, t1, e0 = 0, e1 = 0;
    FILE *fp;
    if (!ho || !u0) return 1;
    if (mft_cal_predict(d, rep, opt, 0, u0, ho) || mft_cal_predict(d, rep, opt, 1, u1, NULL)) return 1;
    for (tr = 0; tr < d->ntrial; ++tr)
        if (ho[d->trial_start[tr]]) { a = d->trial_start[tr]; b = d->trial_start[tr + 1]; break; }
    if (b == 0) { a = 0; b = d->trial_start[1]; }
    for (i = a; i < b; ++i) {
        double F = d->col[MFT_CAL_COL_F][i], u = d->col[MFT_CAL_COL_U][i];
        f0 = F < f0 ? F : f0; f1 = F > f1 ? F : f1;
        y0 = u < y0 ? u : y0; y1 = u > y1 ? u : y1;
        r0[i] = u - u0[i];
        r1[i] = u - u1[i];
        e0 = r0[i] < e0 ? r0[i] : e0; e1 = r0[i] > e1 ? r0[i] : e1;
        e0 = r1[i] < e0 ? r1[i] : e0; e1 = r1[i] > e1 ? r1[i] : e1;
    }
    y1 += 0.05 * (y1 - y0); y0 -= 0.05 * (y1 - y0);
    e1 += 0.05 * (e1 - e0) + 1e-6; e0 -= 0.05 * (e1 - e0) + 1e-6;
    t0 = d->col[MFT_CAL_COL_T] ? d->col[MFT_CAL_COL_T][a] : 0;
    t1 = d->col[MFT_CAL_COL_T] ? d->col[MFT_CAL_COL_T][b - 1] : (double)(b - a);
    fp = fopen(path, "wb");
    if (!fp) return 1;
    fprintf(fp, "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"1000\" height=\"440\" font-family=\"sans-serif\">\n"
                "<rect width=\"1000\" height=\"440\" fill=\"white\"/>\n");
    svg_axes(fp, 70, 40, 380, 330, f0, f1, y0, y1, "F [N]", "u [mm]", "held-out trial: measured vs model");
    for (i = a; i < b; ++i) {
        double x = 70 + (d->col[MFT_CAL_COL_F][i] - f0) / (f1 - f0) * 380,
               y = 40 + 330 - (d->col[MFT_CAL_COL_U][i] - y0) / (y1 - y0) * 330;
        fprintf(fp, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"1.6\" fill=\"#444\"/>\n", x, y);
    }
    svg_poly(fp, d->col[MFT_CAL_COL_F] + a, u0 + a, b - a, f0, f1, y0, y1, 70, 40, 380, 330, "stroke:#d62728;stroke-width:2.2;stroke-dasharray:7 4");
    svg_poly(fp, d->col[MFT_CAL_COL_F] + a, u1 + a, b - a, f0, f1, y0, y1, 70, 40, 380, 330, "stroke:#1f77b4;stroke-width:1.2");
    {
        double *tt = (double *)malloc(sizeof(double) * (size_t)(b - a));
        for (i = a; i < b; ++i) tt[i - a] = d->col[MFT_CAL_COL_T] ? d->col[MFT_CAL_COL_T][i] : (double)(i - a);
        svg_axes(fp, 570, 40, 400, 330, t0, t1, e0, e1, "t [s]", "measured - model [mm]", "residual before (red) and after (blue)");
        svg_poly(fp, tt, r0 + a, b - a, t0, t1, e0, e1, 570, 40, 400, 330, "stroke:#d62728;stroke-width:1");
        svg_poly(fp, tt, r1 + a, b - a, t0, t1, e0, e1, 570, 40, 400, 330, "stroke:#1f77b4;stroke-width:1");
        free(tt);
    }
    fprintf(fp, "<text x=\"70\" y=\"425\" font-size=\"12\" xml:space=\"preserve\"><tspan fill=\"#444\">&#9679; measured</tspan>"
                "<tspan fill=\"#d62728\">    - - baseline (no effect) RMS %.4f mm</tspan><tspan fill=\"#1f77b4\">    &#8212; after the loop RMS %.4f mm</tspan>"
                "<tspan fill=\"black\">    (held-out trial set; effects added:",
            rep->rms_before, rep->rms_after);
    for (i = 0; i < rep->n_added; ++i) fprintf(fp, " %s", mft_cal_effect_name(rep->effects_added[i]));
    fprintf(fp, "%s)</tspan></text>\n</svg>\n", rep->n_added ? "" : " none");
    fclose(fp);
    free(ho);
    free(u0);
    return 0;
}

/* S10 calibration of a CFT file: the final law of its loop (with the
 * effects the CFT data needed removed from it) */
static int calibrate_cft(const char *path, mft_law *law)
{
    mft_cal_data d;
    mft_cal_report rep;
    mft_cal_options opt = mft_cal_options_default();
    int rc = mft_cal_load(&d, path, NULL);
    if (rc) {
        fprintf(stderr, "%s:%d: %s\n", path, d.err_line, d.err_msg);
        return 1;
    }
    if (d.structure != 0) { fprintf(stderr, "%s: --cft needs a CFT data file\n", path); mft_cal_data_free(&d); return 1; }
    rc = mft_cal_run(&d, &opt, &rep);
    if (rc) { fprintf(stderr, "%s: calibration failed: %s\n", path, rep.message); mft_cal_data_free(&d); return 1; }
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
static void compare_ur_theta(const mft_cal_data *d, const mft_cal_report *rep, const mft_cal_options *opt)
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
    for (tr = 0; tr < d->ntrial; ++tr) {
        int a = d->trial_start[tr], n = d->trial_start[tr + 1] - a;
        double *u = (double *)malloc(sizeof(double) * (size_t)n * 3), *ur = u + n, *th = ur + n;
        char name[32];
        m.force_scale = 1.0;
        snprintf(name, sizeof name, "eta_specimen_%d", d->spec_id[d->trial_spec[tr]]);
        for (k = 0; k < rep->np; ++k) if (!strcmp(rep->pname[k], name)) m.force_scale = exp(rep->pval[k]);
        if (u && mft_cal_mft_simulate(&m, n, d->col[MFT_CAL_COL_F] + a, u, ur, th, NULL) == MFT_OK)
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

int main(int argc, char **argv)
{
    const char *path = NULL, *json = NULL, *svg = NULL;
    mft_cal_data d;
    mft_cal_report rep;
    mft_cal_options opt = mft_cal_options_default();
    char *buf;
    size_t n;
    int i, rc, demo_mft = 0;
    const char *cft = NULL, *cft_helic = NULL;
    const char *paths[256]; /* several data files (one per specimen) read as one set */
    int npath = 0;
    mft_cal_read_options ro;
    memset(&ro, 0, sizeof ro);
    for (i = 1; i < argc; ++i) {
        double v[5];
        if (!strcmp(argv[i], "--json") && i + 1 < argc) json = argv[++i];
        else if (!strcmp(argv[i], "--svg") && i + 1 < argc) svg = argv[++i];
        else if (!strcmp(argv[i], "--cft") && i + 1 < argc) cft = argv[++i];
        else if (!strcmp(argv[i], "--cft-helic") && i + 1 < argc) cft_helic = argv[++i];
        else if (!strcmp(argv[i], "--demo-mft")) demo_mft = 1;
        else if (!strcmp(argv[i], "--columns") && i + 1 < argc) ro.columns = argv[++i];
        else if (!strcmp(argv[i], "--sign") && i + 1 < argc) ro.sign = argv[++i];
        else if (!strcmp(argv[i], "--circ") && i + 1 < argc && parse_list(argv[i + 1], v, 5) == 5) {
            double b[2] = {v[3], v[4]};
            ++i;
            if (mft_law_trilinear(&opt.mft_circ, v, b)) { fprintf(stderr, "calibrate: --circ: invalid law\n"); return 2; }
        } else if (!strcmp(argv[i], "--helic") && i + 1 < argc && parse_list(argv[i + 1], v, 1) == 1) {
            ++i;
            if (mft_law_linear(&opt.mft_helic, v[0])) { fprintf(stderr, "calibrate: --helic: invalid law\n"); return 2; }
        } else if (argv[i][0] == '-') {
            fprintf(stderr, "usage: calibrate [DATA.csv ...] [--json FILE] [--svg FILE]\n"
                            "                 [--columns t=Time,u=Extension,F=Load] [--sign compression-positive]\n"
                            "                 [--cft CFT.csv] [--cft-helic HCFT.csv] [--circ k1,k2,k3,l1,l2] [--helic K]\n"
                            "       calibrate --demo-mft [--json FILE] [--svg FILE]\n");
            return 2;
        } else if (npath < (int)(sizeof paths / sizeof paths[0])) path = paths[npath++] = argv[i];
        else { fprintf(stderr, "calibrate: more than %d data files\n", (int)(sizeof paths / sizeof paths[0])); return 2; }
    }
    if (demo_mft) {
        gen_config c = gen_default(), m = gen_default();
        char *csv, *truth;
        c.specimens = 3;
        c.seed = 77;
        m.structure = 1;
        m.effect = "sensor_offset";
        m.specimens = 3;
        m.trials = 2;
        m.Fmax = 1.6;
        m.Fmin = -0.15;
        m.seed = 78;
        printf("--demo-mft: generating mft_demo_cft.csv (clean CFT, 3 specimens x 3 rates) and mft_demo.csv\n"
               "(3-module MFT, 3 specimens x 2 trials, a hidden effect: truth in out/mft_demo_truth.txt)\n\n");
        if (gen_make(&c, &csv, &truth)) return 1;
        if (write_file("out/mft_demo_cft.csv", csv, strlen(csv))) return 1;
        free(csv);
        free(truth);
        if (gen_make_mft(&m, &csv, &truth)) return 1;
        if (write_file("out/mft_demo.csv", csv, strlen(csv)) || write_file("out/mft_demo_truth.txt", truth, strlen(truth))) return 1;
        free(csv);
        free(truth);
        path = "out/mft_demo.csv";
        cft = "out/mft_demo_cft.csv";
    }
    if (cft && calibrate_cft(cft, &opt.mft_circ)) return 1;
    if (cft_helic) {
        mft_law hl;
        if (calibrate_cft(cft_helic, &hl)) return 1;
        if (mft_law_linear(&opt.mft_helic, hl.k[0])) return 1; /* the helical fold is linear */
    }
    if (!path) {
        gen_config c = gen_default();
        char *csv, *truth;
        c.effect = "friction";
        c.specimens = 6;
        c.seed = 2026;
        printf("no data file given: generating out/demo.csv (6 specimens x 3 rates, hidden effect in out/demo_truth.txt)\n"
               "usage: calibrate DATA.csv [--json FILE] [--svg FILE]\n\n");
        if (gen_make(&c, &csv, &truth)) return 1;
        if (write_file("out/demo.csv", csv, strlen(csv)) || write_file("out/demo_truth.txt", truth, strlen(truth))) return 1;
        free(csv);
        free(truth);
        path = "out/demo.csv";
    }
    if (npath == 0) paths[npath++] = path;
    rc = mft_cal_load_files(&d, npath, paths, &ro, NULL);
    if (rc) {
        const char *bad = d.err_file >= 0 && d.err_file < npath ? paths[d.err_file] : "calibrate";
        if (rc == MFT_ERR_PARSE && d.err_field > 0) fprintf(stderr, "%s:%d: field %d: %s\n", bad, d.err_line, d.err_field, d.err_msg);
        else if (rc == MFT_ERR_PARSE) fprintf(stderr, "%s:%d: %s\n", bad, d.err_line, d.err_msg);
        else fprintf(stderr, "%s: %s\n", bad, d.err_msg[0] ? d.err_msg : mft_result_string(rc));
        if (json) { /* the JSON report is written on failure too, with the reason */
            memset(&rep, 0, sizeof rep);
            snprintf(rep.message, sizeof rep.message, "%.100s:%d: %.180s", bad, d.err_line, d.err_msg[0] ? d.err_msg : mft_result_string(rc));
            write_json(json, &rep);
        }
        return 1;
    }
    if (d.structure == 1 && !cft && opt.mft_circ.nseg == 0)
        printf("note: MFT data without --cft or --circ: the circular law is Table S1's\n");
    rc = mft_cal_run(&d, &opt, &rep);
    n = mft_cal_report_text(&rep, &d, NULL, 0);
    buf = (char *)malloc(n + 1);
    mft_cal_report_text(&rep, &d, buf, n + 1);
    fputs(buf, stdout);
    free(buf);
    if (!rc && rep.is_mft) compare_ur_theta(&d, &rep, &opt);
    if (json && write_json(json, &rep) == 0) printf("json report: %s\n", json);
    if (rc) {
        fprintf(stderr, "calibrate: %s\n", rep.message[0] ? rep.message : mft_result_string(rc));
        mft_cal_data_free(&d);
        return 1;
    }
    if (svg && !rc) {
        rc = write_svg(svg, &d, &rep, &opt);
        if (!rc) printf("picture: %s\n", svg);
    }
    mft_cal_data_free(&d);
    return rc;
}
