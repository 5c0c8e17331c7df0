/* Reading table for the four-module fully bistable MFT (issues 5 and 6):
 * the 128-combination S11 sweep for every cell of
 *   helical law {Table S1 trilinear on all 7 folds, CHOSEN trilinear}
 *   x SPC/TPC pattern of the 3 interfaces (8) x handedness {standard,
 *   alternating} x H {pi R, 2 pi R}
 * scored against the SI's S11/S12 statements with the thresholds of
 * docs/STUDIES.md §3 (fixed before the table was run).
 *
 *   cc -O2 -I.. reading_table.c -lm && ./a.out [table.md]
 *
 * The CHOSEN helical law k = [1.3, -1.0, 1.3] N/mm^2, breakpoints [0.2, 1.3]
 * mm is NOT FROM THE SI (its wedge moment h(w) < 0 near w* so a helical
 * wedge can stay open, docs/STUDIES.md §4). */
#define MFT_IMPLEMENTATION
#include "../mft.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

typedef struct score {
    int n, has1b, one_open_ok, uni, peak13, branches, elong_modes, zero_peak, free_end_zero, second_peak;
    double one_open_frac;
    int ntwins, nfailed;
    char labels[1024];
} score;

static void score_cell(const mft_model *M, const mft_state *s, int n, score *sc)
{
    double tref = 0.0, l0 = M->N * M->l, emin = 1e300, emax = -1e300;
    int i, c4[4] = {0, 0, 0, 0}, imax, near13 = 0, near23 = 0, one = 0, ce[10], cd[64], nfe = 0, fe_ok = 1;
    int peaks[10], np = 0, k, nsec = 0, secmax = 0;
    memset(sc, 0, sizeof *sc);
    sc->n = n;
    sc->has1b = mft_state_find(s, n, "1B") >= 0;
    for (i = 0; i < n; ++i) if (fabs(s[i].end.theta) > fabs(tref)) tref = s[i].end.theta;
    for (i = 0; i < n; ++i) {
        double th = tref != 0.0 ? s[i].end.theta / tref : 0.0, e = s[i].end.uz / l0;
        int b = (int)floor((th + 1.0 / 6.0) * 3.0), oh = mft_state_open_helical(M, &s[i]);
        if (b >= 0 && b < 4) c4[b]++;
        if (fabs(th - 1.0 / 3.0) < 0.05) near13++;
        if (fabs(th - 2.0 / 3.0) < 0.05) near23++;
        if (oh == 1) ++one;
        if (e < emin) emin = e;
        if (e > emax) emax = e;
        if (oh == 1 && s[i].bits[mft_fold_bit_helical(M, M->N - 1)]) {
            ++nfe;
            if (fabs(s[i].end.us) / l0 >= 1.0 / 16.0) fe_ok = 0;
        }
    }
    sc->one_open_frac = n ? (double)one / n : 0.0;
    sc->one_open_ok = sc->one_open_frac > 0.5;
    imax = 0;
    for (i = 1; i < 4; ++i) if (c4[i] > c4[imax]) imax = i;
    sc->uni = n > 0;
    for (i = 0; i < 4; ++i) if (i != imax && c4[i] == c4[imax]) sc->uni = 0;
    for (i = 0; i < imax; ++i) if (c4[i] > c4[i + 1]) sc->uni = 0;
    for (i = imax; i < 3; ++i) if (c4[i + 1] > c4[i]) sc->uni = 0;
    sc->peak13 = sc->uni && imax == 1;
    sc->branches = n > 0 && near13 >= 0.1 * n && near23 >= 0.1 * n;
    /* elongation modes */
    {
        double *v = (double *)malloc(sizeof(double) * (size_t)(n + 1));
        for (i = 0; i < n; ++i) v[i] = s[i].end.uz / l0;
        mft_histogram(v, n, emin, emax + 1e-12 * (1.0 + fabs(emax)), 10, ce);
        for (i = 0; i < n; ++i) v[i] = fabs(s[i].end.us) / l0;
        mft_histogram(v, n, 0.0, 4.0, 64, cd);
        free(v);
    }
    for (i = 0; i < 10; ++i) {
        int l = i > 0 ? ce[i - 1] : -1, r = i < 9 ? ce[i + 1] : -1;
        if (ce[i] >= 0.1 * n && ce[i] >= l && ce[i] >= r && (ce[i] > l || ce[i] > r)) peaks[np++] = i;
    }
    {
        int merged[10], nm = 0;
        for (k = 0; k < np; ++k) {
            if (nm > 0) {
                int a = merged[nm - 1], b = peaks[k], j, sep = 0;
                int mn = ce[a] < ce[b] ? ce[a] : ce[b];
                for (j = a + 1; j < b; ++j) if (ce[j] <= 0.5 * mn) sep = 1;
                if (!sep) { if (ce[b] > ce[a]) merged[nm - 1] = b; continue; }
            }
            merged[nm++] = peaks[k];
        }
        sc->elong_modes = nm;
    }
    sc->zero_peak = n > 0;
    for (i = 1; i < 64; ++i) if (cd[i] >= cd[0]) sc->zero_peak = 0;
    sc->free_end_zero = nfe > 0 && fe_ok;
    for (i = 0; i < n; ++i) { double d = fabs(s[i].end.us) / l0; if (d >= 0.125 && d <= 0.625) ++nsec; }
    for (i = 2; i < 10; ++i) if (cd[i] > secmax) secmax = cd[i];
    sc->second_peak = n > 0 && nsec >= 0.1 * n && secmax < cd[0] && cd[1] < secmax;
    sc->labels[0] = 0;
    for (i = 0; i < n; ++i) {
        size_t L = strlen(sc->labels);
        if (L + 5 < sizeof sc->labels) sprintf(sc->labels + L, "%s%s", i ? " " : "", s[i].label);
    }
}

static const char *yesno(int v) { return v ? "yes" : "no"; }

int main(int argc, char **argv)
{
    const char *out = argc > 1 ? argv[1] : "reading_table.md";
    static mft_state st[512];
    double kc[3] = {0.9, -0.2, 0.6}, bc[2] = {0.2, 1.3}, kh[3] = {1.3, -1.0, 1.3}, bh[2] = {0.2, 1.3};
    int kin, law, pat, hand, hf, ncell = 0, nmeet = 0, nsat, best = 0;
    static char lablines[192][1200];
    FILE *f = fopen(out, "w");
    clock_t t0 = clock();
    if (!f) { fprintf(stderr, "cannot write %s\n", out); return 1; }
    fprintf(f, "| kinematics | helical law | interfaces | hand | H | states | failed / inadmissible | 1B | 1 open helical | slope unimodal / peak 1/3 / branches | elong. modes | defl. zero peak / free-end in zero / 2nd peak | SI statements met |\n");
    fprintf(f, "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (kin = 0; kin < 2; ++kin)
    for (law = 0; law < 2; ++law)
        for (pat = 0; pat < 8; ++pat)
            for (hand = 0; hand < 3; ++hand)
                for (hf = 1; hf <= 2; ++hf) {
                    static const char *hname[3] = {"std", "alt-s", "alt-z"};
                    mft_config cfg = mft_config_default();
                    mft_model M;
                    mft_sweep_info info;
                    score sc;
                    char msg[160], pname[16];
                    int m, n, meets;
                    cfg.n_modules = 4;
                    cfg.H_factor = hf;
                    cfg.kinematics = kin ? MFT_KIN_FREE_ENDS : MFT_KIN_LITERAL;
                    if (law == 0) mft_law_trilinear(&cfg.helic_default, kc, bc);
                    else mft_law_trilinear(&cfg.helic_default, kh, bh);
                    for (m = 0; m < 3; ++m) {
                        cfg.connector[m] = (pat >> (2 - m)) & 1 ? MFT_CON_TPC : MFT_CON_SPC;
                        pname[m] = cfg.connector[m] == MFT_CON_SPC ? 'S' : 'T';
                    }
                    pname[3] = 0;
                    for (m = 0; m < 4; ++m)
                        cfg.hand[m] = hand && (m % 2) ? (hand == 1 ? MFT_HAND_MIRRORED : MFT_HAND_MIRRORED_Z) : MFT_HAND_STANDARD;
                    if (mft_model_init(&M, &cfg, msg, sizeof msg) != MFT_OK) { fprintf(stderr, "%s\n", msg); return 1; }
                    n = mft_sweep(&M, NULL, st, 512, NULL, &info);
                    if (n < 0) { fprintf(stderr, "sweep failed: %s\n", mft_result_string(n)); return 1; }
                    score_cell(&M, st, n, &sc);
                    meets = n == 34 && sc.has1b && sc.one_open_ok && sc.uni && sc.peak13 && sc.branches &&
                            sc.elong_modes == 2 && sc.zero_peak && sc.free_end_zero && sc.second_peak;
                    nsat = (n == 34) + sc.has1b + sc.one_open_ok + (sc.uni && sc.peak13 && sc.branches) +
                           (sc.elong_modes == 2) + (sc.zero_peak && sc.free_end_zero && sc.second_peak);
                    if (nsat > best) best = nsat;
                    ++ncell;
                    nmeet += meets;
                    fprintf(f, "| %s | %s | %s | %s | %dπR | %d%s | %d / %d | %s | %.2f | %s / %s / %s | %d | %s / %s / %s | %d/6 |\n",
                            kin ? "free ends" : "literal", law ? "chosen, not from the SI" : "Table S1 trilinear", pname,
                            hname[hand], hf, n, info.ntwins ? " (twins)" : "", info.nfailed, info.ninadmissible, yesno(sc.has1b),
                            sc.one_open_frac, yesno(sc.uni), yesno(sc.peak13), yesno(sc.branches), sc.elong_modes,
                            yesno(sc.zero_peak), yesno(sc.free_end_zero), yesno(sc.second_peak), nsat);
                    snprintf(lablines[ncell - 1], sizeof lablines[0], "- %s, %s, %s, %s, H = %d pi R (%d): %s",
                             kin ? "free ends" : "literal", law ? "chosen" : "Table S1 trilinear", pname, hname[hand], hf, n, sc.labels);
                    printf("%-9s %-8s %s %-5s H=%dpiR: %3d states (failed %d, inadmissible %d, saddles %d, twins %d) 1B %s, %d/6\n",
                           kin ? "free-ends" : "literal", law ? "chosen" : "S1-tri", pname, hname[hand], hf, n, info.nfailed,
                           info.ninadmissible, info.nsaddle, info.ntwins, yesno(sc.has1b), nsat);
                    fflush(stdout);
                }
    fprintf(f, "\n%d cells run (2 kinematics x 2 helical laws x 8 interface patterns x 3 handedness patterns x 2 H), %d meet every statement, the best meets %d of 6. "
               "Helical law \"chosen\": trilinear k = [1.3, -1.0, 1.3] N/mm^2, breakpoints [0.2, 1.3] mm, chosen, not from the SI. "
               "Interfaces listed from interface 0 (at the base) to 2; S = SPC, T = TPC; alt-s / alt-z = modules 1 and 3 mirrored in s / in z. "
               "States with an element rotation above pi/2 are inadmissible (counted, not kept). The six statements: 34 states; 1B stable; "
               "most states with one open helical fold; slope unimodal with peak and branches at 1/3, 2/3; elongation bimodal; deflection "
               "zero peak incl. free-end-only states and a secondary peak over [1/8, 5/8].\n",
            ncell, nmeet, best);
    fprintf(f, "\nStable-state labels per cell (SI: 34 states including 1B; twins appear twice):\n\n");
    for (law = 0; law < ncell; ++law) fprintf(f, "%s\n", lablines[law]);
    fclose(f);
    printf("%d cells, %d meet every statement; %.1f s; table in %s\n", ncell, nmeet,
           (double)(clock() - t0) / CLOCKS_PER_SEC, out);
    return 0;
}
