/* S11 state sweep of the four-module fully bistable MFT, its Hamming-1
 * transition graph, the p2-style pathway to 1B, and the S12 distributions.
 *
 *   cc -std=c99 -O2 -I. examples/s11_sweep.c -o build/s11_sweep -lm
 *   build/s11_sweep [outdir]        (default out/)
 *
 * The helical fold law is CHOSEN, NOT FROM THE SI: trilinear k = [1.3, -1.0,
 * 1.3] N/mm^2, breakpoints [0.2, 1.3] mm (docs/STUDIES.md); Table S1's law
 * cannot hold a helical wedge open (docs/MODEL.md, "The wedge"). Circular
 * folds: Table S1. Interfaces SPC, TPC, SPC; all modules standard; H = 2 pi R (default).
 * Writes s11_states.csv, s11_graph.dot, s11_graph.svg (drawn by the
 * library), s12_hist.csv and s12_hist.svg into outdir. */
#if !defined(_WIN32) && !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L
#endif
#define MFT_IMPLEMENTATION
#include "mft.h"
#include "mft_svg.h"

#define NBIN 13

/* one histogram panel: counts of n values in NBIN bins over [lo, hi] */
static void hist_panel(msvg *g, double px, const double *v, int n, double lo, double hi, const char *title,
                       const char *xlabel)
{
    msvg_plot p;
    int c[NBIN], i, cmax = 1;
    double cv[NBIN];
    mft_histogram(v, n, lo, hi, NBIN, c);
    for (i = 0; i < NBIN; ++i) { cv[i] = c[i]; if (c[i] > cmax) cmax = c[i]; }
    msvg_plot_begin(&p, g, px, 80, 215, 190, lo, hi, 0.0, cmax * 1.15, xlabel, "stable states [count]", title);
    msvg_bars(&p, lo, hi, cv, NBIN, msvg_area("#4a7fb5", "white", 1.0), 1);
    msvg_zero_lines(&p);
    msvg_plot_end(&p);
}

int main(int argc, char **argv)
{
    const char *dir = "out";
    char path[512], msg[160];
    mft_config cfg = mft_config_default();
    mft_model M;
    static mft_state st[256];
    int edges[4096], path_idx[64], n = 0, ne, i, k, from, to, np;
    mft_result rc;
    mft_sweep_info info;
    double kh[3] = {1.3, -1.0, 1.3}, bh[2] = {0.2, 1.3}, tref = 0.0, l0;
    double th[256], el[256], de[256];
    int ch[NBIN], ce[NBIN], cd[NBIN];
    clock_t t0 = clock();
    double secs;
    FILE *f;
    msvg g;

    if ((i = ex_check_args(argc, argv, "usage: s11_sweep [--quiet] [outdir]   (default out/)\n", "--quiet")) >= 0)
        return i;
    for (i = 1; i < argc; ++i) /* [--quiet] [outdir]: --quiet accepted, the sweep takes ~0.1 s */
        if (strcmp(argv[i], "--quiet")) dir = argv[i];
    if (!ex_mkdir_p(dir)) return 1;
    cfg.n_modules = 4;
    mft_law_trilinear(&cfg.helic_default, kh, bh);
    if (mft_model_init(&M, &cfg, msg, sizeof msg) != MFT_OK) { fprintf(stderr, "%s\n", msg); return 1; }
    rc = mft_sweep(&M, NULL, st, 256, &n, NULL, &info, NULL);
    secs = (double)(clock() - t0) / CLOCKS_PER_SEC;
    if (rc != MFT_OK) { fprintf(stderr, "sweep: %s\n", mft_result_string(rc)); return 1; }
    l0 = M.N * M.l;
    for (i = 0; i < n; ++i) if (fabs(st[i].end.theta) > fabs(tref)) tref = st[i].end.theta; /* signed */
    printf("four-module fully bistable MFT, helical law CHOSEN (not from the SI) k=[1.3,-1.0,1.3] brk=[0.2,1.3];\n");
    printf("circular Table S1; interfaces SPC,TPC,SPC; standard; H = %g pi R\n", M.H / (3.14159265358979323846 * M.R));
    printf("combinations %d, converged %d, saddles %d (rescued by the unstable mode %d), failed %d\n",
           info.ncombos, info.nconverged, info.nsaddle, info.nrescued, info.nfailed);
    printf("stable states: %d (SI: 34); labels held by two configurations: %d\n", n, info.ntwins);
    printf("sweep time: %.3f s (one core)\n", secs);
    printf("label bits    openH seeds   theta/ref  uz/l0     us/l0\n");
    for (i = 0; i < n; ++i) {
        printf("%-5s ", st[i].label);
        for (k = 0; k < st[i].nbits; ++k) putchar(st[i].bits[k] ? '1' : '0');
        printf("  %d   %3d  %8.4f  %8.4f  %8.4f%s\n", mft_state_open_helical(&M, &st[i]), st[i].seeds,
               st[i].end.theta / tref, st[i].end.uz / l0, st[i].end.us / l0, st[i].twin ? "  (twin)" : "");
    }
    printf("labels:");
    for (i = 0; i < n; ++i) printf(" %s", st[i].label);
    printf("\n");
    if (mft_graph_hamming(st, n, edges, 2048, &ne) != MFT_OK) ne = 0;
    printf("Hamming-1 edges: %d\n", ne);
    (void)mft_state_find(st, n, "00", &from); /* -1 when not found */
    (void)mft_state_find(st, n, "1B", &to);
    if (to < 0) printf("1B (0011011) is NOT a stable state in this reading\n");
    else if (from < 0) printf("00 is not stable: no pathway\n");
    else {
        if (mft_graph_shortest_path(n, edges, ne, 0, from, to, path_idx, 64, &np, M.alloc_ctx) != MFT_OK) np = 0;
        if (np <= 0) printf("pathway 00 -> 1B: none in the Hamming graph\n");
        else {
            printf("pathway (p2-style) 00 -> 1B:");
            for (i = 0; i < np; ++i) printf(" %s%s", i ? "-> " : "", st[path_idx[i]].label);
            printf("\n");
        }
    }
    /* a second pathway, all closed -> all open, to show the BFS when 1B is absent */
    {
        char top[20];
        int allb[64] = {0}, t;
        for (k = 0; k < 2 * M.N - 1; ++k) allb[k] = 1;
        mft_state_label(allb, 2 * M.N - 1, top);
        (void)mft_state_find(st, n, top, &t);
        if (from >= 0 && t >= 0) {
            if (mft_graph_shortest_path(n, edges, ne, 0, from, t, path_idx, 64, &np, M.alloc_ctx) != MFT_OK) np = 0;
            printf("pathway 00 -> %s:", top);
            if (np <= 0) printf(" none");
            for (i = 0; i < np; ++i) printf(" %s%s", i ? "-> " : "", st[path_idx[i]].label);
            printf("\n");
        }
    }
    snprintf(path, sizeof path, "%s/s11_states.csv", dir);
    mft_states_write_csv(path, &M, st, n, tref, l0);
    snprintf(path, sizeof path, "%s/s11_graph.dot", dir);
    mft_graph_write_dot(path, st, n, edges, ne, NULL, 0, tref,
                        "S11 four-module MFT (helical law chosen, not from the SI)");
    snprintf(path, sizeof path, "%s/s11_graph.svg", dir);
    mft_graph_write_svg(path, st, n, edges, ne, NULL, 0, tref,
                        "S11 four-module MFT, Hamming-1 graph (helical law chosen, not from the SI)");
    /* S12 distributions (equal weight per stable state) */
    for (i = 0; i < n; ++i) { th[i] = st[i].end.theta / tref; el[i] = st[i].end.uz / l0; de[i] = st[i].end.us / l0; }
    {
        double elo = 0.0, ehi = 0.0, dlo = 0.0, dhi = 0.0;
        for (i = 0; i < n; ++i) {
            if (el[i] < elo) elo = el[i];
            if (el[i] > ehi) ehi = el[i];
            if (de[i] < dlo) dlo = de[i];
            if (de[i] > dhi) dhi = de[i];
        }
        ehi += 1e-9; dhi += 1e-9;
        mft_histogram(th, n, -1.0 / 24.0, 1.0 + 1.0 / 24.0, NBIN, ch); /* 13 bins centred at k/12 */
        mft_histogram(el, n, elo, ehi, NBIN, ce);
        mft_histogram(de, n, dlo, dhi, NBIN, cd);
        snprintf(path, sizeof path, "%s/s12_hist.csv", dir);
        f = fopen(path, "w");
        if (f) {
            fprintf(f, "quantity,bin,lo,hi,count\n");
            for (i = 0; i < NBIN; ++i) fprintf(f, "theta_norm,%d,%.6g,%.6g,%d\n", i, (i - 0.5) / 12.0, (i + 0.5) / 12.0, ch[i]);
            for (i = 0; i < NBIN; ++i) fprintf(f, "uz_l0,%d,%.6g,%.6g,%d\n", i, elo + (ehi - elo) * i / NBIN, elo + (ehi - elo) * (i + 1) / NBIN, ce[i]);
            for (i = 0; i < NBIN; ++i) fprintf(f, "us_l0,%d,%.6g,%.6g,%d\n", i, dlo + (dhi - dlo) * i / NBIN, dlo + (dhi - dlo) * (i + 1) / NBIN, cd[i]);
            fclose(f);
        }
        snprintf(path, sizeof path, "%s/s12_hist.svg", dir);
        if (msvg_open(&g, path, 980, 330)) {
            msvg_title(&g, "S12: distributions over the stable states (equal weight; helical law chosen, not from the SI)", "");
            hist_panel(&g, 80, th, n, -1.0 / 24.0, 1.0 + 1.0 / 24.0, "end slope (bins centred at k/12)",
                       "&#920; = &#952; / &#952;_ref [-]");
            hist_panel(&g, 400, el, n, elo, ehi, "elongation", "u_z / l0 [-] (l0 = N l)");
            hist_panel(&g, 720, de, n, dlo, dhi, "deflection", "u_r / l0 [-]");
            if (!msvg_close(&g)) fprintf(stderr, "cannot write %s\n", path);
        }
    }
    printf("wrote %s/s11_states.csv, s11_graph.dot, s11_graph.svg, s12_hist.csv, s12_hist.svg\n", dir);
    return 0;
}
