/* Reading table for the four-module fully bistable MFT (docs/MODEL.md §12):
 * the 128-combination S11 sweep for every cell of
 *   kinematics {literal, free ends} x helical law {Table S1 trilinear on all
 *   7 folds, CHOSEN trilinear} x SPC/TPC pattern of the 3 interfaces (8) x
 *   handedness {standard, alternating in s, alternating in z} x H {pi R, 2 pi R}
 * (192 cells) scored against the SI's S11/S12 statements with the thresholds
 * of docs/STUDIES.md §3 (fixed before the table was run); then a wider scan
 * (helical middle slopes -0.3 .. -1.5, beta 55 .. 65 deg, H pi R .. 2 pi R,
 * every pattern and handedness, both kinematics) for the statement that
 * discriminates: the largest fraction of stable states with exactly one open
 * helical fold, per reading family.
 *
 *   cc -O2 -I. examples/reading_table.c -lm && ./a.out [table.md [counts.md]]
 *
 * Parameters of the fully bistable MFT that the SI does not give and this
 * study assumes: N = 4 and seven bistable folds (from S11), R, l, beta and
 * the circular law from Table S1 (which describes the semi-bistable MFT), a
 * bistable helical law (none given), H, the SPC/TPC pattern and handedness,
 * eps = 1e-4.
 *
 * The CHOSEN helical law k = [1.3, -1.0, 1.3] N/mm^2, breakpoints [0.2, 1.3]
 * mm is NOT FROM THE SI (its wedge moment h(w) < 0 near w* so a helical
 * wedge can stay open, docs/STUDIES.md §4). */
#define MFT_IMPLEMENTATION
#include "../mft.h"
#include <math.h>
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
    sc->has1b = mft_state_find(s, n, "1B", &k) == MFT_OK;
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

/* one cell of the wider scan: returns the number of stable states (< 0:
 * geometry refused or sweep failed), the single-open fraction in *frac */
static int scan_cell(int kin, int law, double mid, double beta, double hf, int pat, int hand, mft_state *st,
                     double *frac, int *has34_1b, int *nfailed)
{
    double kc[3] = {0.9, -0.2, 0.6}, bc[2] = {0.2, 1.3}, kh[3] = {1.3, -1.0, 1.3}, bh[2] = {0.2, 1.3};
    mft_config cfg = mft_config_default();
    mft_model M;
    mft_sweep_info info;
    int m, n = 0, one = 0, i, rc;
    cfg.n_modules = 4;
    cfg.H_factor = hf;
    cfg.beta_deg = beta;
    cfg.kinematics = kin ? MFT_KIN_FREE_ENDS : MFT_KIN_LITERAL;
    kh[1] = mid;
    if (law == 0) mft_law_trilinear(&cfg.helic_default, kc, bc);
    else mft_law_trilinear(&cfg.helic_default, kh, bh);
    for (m = 0; m < 3; ++m) cfg.connector[m] = (pat >> (2 - m)) & 1 ? MFT_CON_TPC : MFT_CON_SPC;
    for (m = 0; m < 4; ++m)
        cfg.hand[m] = hand && (m % 2) ? (hand == 1 ? MFT_HAND_MIRRORED : MFT_HAND_MIRRORED_Z) : MFT_HAND_STANDARD;
    if (mft_model_init(&M, &cfg, NULL, 0) != MFT_OK) return -1;
    if ((rc = mft_sweep(&M, NULL, st, 512, &n, NULL, &info, NULL)) != MFT_OK) return rc;
    for (i = 0; i < n; ++i) one += mft_state_open_helical(&M, &st[i]) == 1;
    *frac = n ? (double)one / n : 0.0;
    *has34_1b = n == 34 && mft_state_find(st, n, "1B", &i) == MFT_OK;
    *nfailed = info.nfailed;
    return n;
}

/* The wider scan, one row per family (kinematics x law class x handedness). */
static void wide_scan(FILE *f)
{
    static const double mids[5] = {-0.3, -0.6, -0.9, -1.2, -1.5}, betas[3] = {55.0, 60.0, 65.0}, hfs[3] = {1.0, 1.5, 2.0};
    static const char *hname[3] = {"std", "alt-s", "alt-z"};
    static mft_state st[512];
    int kin, law, hand, im, ib, ih, pat, total = 0;
    double gbest = 0.0;
    clock_t t0 = clock();
    fprintf(f, "\n## The statement that discriminates: one open helical fold\n\n");
    fprintf(f, "S12: \"most stable states contain a single open helical fold\". Wider scan: helical law Table S1 "
               "trilinear, or trilinear k = [1.3, m, 1.3] N/mm^2 (breakpoints [0.2, 1.3] mm; m in {-0.3, -0.6, -0.9, "
               "-1.2, -1.5}; chosen, not from the SI), beta in {55, 60, 65} deg, H in {1, 1.5, 2} pi R (geometries "
               "with l tan(beta) >= H skipped), every SPC/TPC pattern (8); per family the largest fraction of stable "
               "states with exactly one open helical fold, where it occurs, how many cells exceed 1/2, and how many "
               "give 34 states with 1B.\n\n");
    fprintf(f, "| family: kinematics, helical law, handedness | cells | largest single-open fraction | at (m, beta, H, pattern) | states there | cells > 1/2 | cells with 34 + 1B | cells with failed relaxations |\n");
    fprintf(f, "|---|---|---|---|---|---|---|---|\n");
    for (kin = 0; kin < 2; ++kin)
        for (law = 0; law < 2; ++law)
            for (hand = 0; hand < 3; ++hand) {
                double best = -1.0, bm = 0, bb = 0, bh = 0;
                int bp = 0, bn = 0, ncell = 0, nmaj = 0, n341b = 0, nfl = 0;
                for (im = 0; im < (law ? 5 : 1); ++im)
                    for (ib = 0; ib < 3; ++ib)
                        for (ih = 0; ih < 3; ++ih)
                            for (pat = 0; pat < 8; ++pat) {
                                double fr = 0.0;
                                int h341b = 0, nf = 0;
                                int n = scan_cell(kin, law, mids[im], betas[ib], hfs[ih], pat, hand, st, &fr, &h341b, &nf);
                                if (n < 0) continue;
                                ++ncell;
                                nmaj += fr > 0.5;
                                n341b += h341b;
                                nfl += nf > 0;
                                if (fr > best) { best = fr; bm = mids[im]; bb = betas[ib]; bh = hfs[ih]; bp = pat; bn = n; }
                            }
                total += ncell;
                if (best > gbest) gbest = best;
                {
                    char pn[4];
                    int m;
                    for (m = 0; m < 3; ++m) pn[m] = (bp >> (2 - m)) & 1 ? 'T' : 'S';
                    pn[3] = 0;
                    if (law)
                        fprintf(f, "| %s, invented trilinear, %s | %d | **%.2f** | m = %.1f, %.0f deg, %.1f pi R, %s | %d | %d | %d | %d |\n",
                                kin ? "free ends" : "literal", hname[hand], ncell, best, bm, bb, bh, pn, bn, nmaj, n341b, nfl);
                    else
                        fprintf(f, "| %s, Table S1 trilinear, %s | %d | **%.2f** | %.0f deg, %.1f pi R, %s | %d | %d | %d | %d |\n",
                                kin ? "free ends" : "literal", hname[hand], ncell, best, bb, bh, pn, bn, nmaj, n341b, nfl);
                }
                printf("wide scan: %s law %d hand %s: %d cells, best single-open fraction %.2f\n", kin ? "free-ends" : "literal",
                       law, hname[hand], ncell, best);
                fflush(stdout);
            }
    fprintf(f, "\n%d cells in the wider scan; the largest single-open fraction anywhere is %.2f (%.0f s CPU).\n", total, gbest,
            (double)(clock() - t0) / CLOCKS_PER_SEC);
}

int main(int argc, char **argv)
{
    const char *out = argc > 1 ? argv[1] : "out/reading_table.md";
    const char *cout_ = argc > 2 ? argv[2] : NULL;
    static int cnt[192], fail[192], has1b[192];
    FILE *fc;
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
                    mft_result rc = mft_sweep(&M, NULL, st, 512, &n, NULL, &info, NULL);
                    if (rc != MFT_OK) { fprintf(stderr, "sweep failed: %s\n", mft_result_string(rc)); return 1; }
                    score_cell(&M, st, n, &sc);
                    meets = n == 34 && sc.has1b && sc.one_open_ok && sc.uni && sc.peak13 && sc.branches &&
                            sc.elong_modes == 2 && sc.zero_peak && sc.free_end_zero && sc.second_peak;
                    nsat = (n == 34) + sc.has1b + sc.one_open_ok + (sc.uni && sc.peak13 && sc.branches) +
                           (sc.elong_modes == 2) + (sc.zero_peak && sc.free_end_zero && sc.second_peak);
                    if (nsat > best) best = nsat;
                    ++ncell;
                    nmeet += meets;
                    cnt[ncell - 1] = n; fail[ncell - 1] = info.nfailed; has1b[ncell - 1] = sc.has1b;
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
    wide_scan(f);
    fprintf(f, "\nStable-state labels per cell (SI: 34 states including 1B; twins appear twice):\n\n");
    for (law = 0; law < ncell; ++law) fprintf(f, "%s\n", lablines[law]);
    fclose(f);
    /* the README's count tables: 192 cells, a cell with failed relaxations flagged */
    fc = cout_ ? fopen(cout_, "w") : NULL;
    if (fc) {
        int nflag = 0, c;
        for (c = 0; c < ncell; ++c) nflag += fail[c] > 0;
        fprintf(fc, "<!-- written by build/reading_table (make docs); do not edit -->\n");
        fprintf(fc, "Stable states per cell (✓: 1B stable; **†**: some of the 128 relaxations failed, so the count is a lower bound — %d of %d cells).\n\n", nflag, ncell);
        for (kin = 0; kin < 2; ++kin)
            for (hf = 1; hf <= 2; ++hf) {
                fprintf(fc, "**%s, H = %dπR**\n\n| pattern | S1 law, std | S1, alt-s | S1, alt-z | chosen law, std | chosen, alt-s | chosen, alt-z |\n|---|---|---|---|---|---|---|\n",
                        kin ? "free ends" : "literal", hf);
                for (pat = 0; pat < 8; ++pat) {
                    char pn[4];
                    int m;
                    for (m = 0; m < 3; ++m) pn[m] = (pat >> (2 - m)) & 1 ? 'T' : 'S';
                    pn[3] = 0;
                    fprintf(fc, "| %s |", pn);
                    for (law = 0; law < 2; ++law)
                        for (hand = 0; hand < 3; ++hand) {
                            c = (((kin * 2 + law) * 8 + pat) * 3 + hand) * 2 + (hf - 1);
                            fprintf(fc, " %d%s%s |", cnt[c], has1b[c] ? " ✓" : "", fail[c] ? " †" : "");
                        }
                    fprintf(fc, "\n");
                }
                fprintf(fc, "\n");
            }
        fclose(fc);
    }
    printf("%d cells, %d meet every statement; %.1f s; table in %s\n", ncell, nmeet,
           (double)(clock() - t0) / CLOCKS_PER_SEC, out);
    return 0;
}
