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
 *   ./a.out [--main-only] --shard k/K shard_k.txt       (k = 1..K: a share of the cells)
 *   ./a.out --merge table.md counts.md shard_*.txt      (byte-identical to one run)
 * Progress (cells done, time left) on stderr unless --quiet; --iterations
 * (anywhere, one-thread build): the Newton iterations of the relaxations,
 * converged against failed, on stderr (examples/relax_trace.h).
 * --main-only: the 192 cells without the wider scan. Built with -fopenmp
 * (make OPENMP=1) the cells run on every core; the output is the same.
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
#if !defined(_WIN32) && !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L /* isatty: a progress line rewritten in place on a terminal */
#endif
#define MFT_IMPLEMENTATION
#include "relax_trace.h" /* --iterations: where the Newton iterations went */
#include "../mft.h"
#include "mft_svg.h" /* ex_progress */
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
        double *v = (double *)calloc((size_t)(n + 1), sizeof(double));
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

/* ---- the work units: the 192 cells of the table, then the cells of the
 * wider scan; each one computed on its own (in parallel under OpenMP, or
 * a share of them per --shard), then rendered in one order ---- */
#define NMAIN 192
#define NWIDE (2 * 2 * 3 * 5 * 3 * 3 * 8) /* kin, law, hand, mid, beta, H, pattern */
#define NUNIT (NMAIN + NWIDE)
static const double mids[5] = {-0.3, -0.6, -0.9, -1.2, -1.5}, betas[3] = {55.0, 60.0, 65.0}, hfs[3] = {1.0, 1.5, 2.0};
static const char *hname[3] = {"std", "alt-s", "alt-z"};

typedef struct unit_res {
    int  done, n, fail, has1b, meets, nsat; /* main cell; wide cell: n, fail = failed relaxations */
    int  h341b;                             /* wide cell: 34 states with 1B                       */
    double fr;                              /* wide cell: single-open fraction                    */
    char row[640], lab[1200], out[200];     /* main cell: table row, labels line, stdout line     */
} unit_res;

/* unit u of the wider scan as (kin, law, hand, im, ib, ih, pat); 0: not a cell
 * (the Table S1 law has one middle slope) */
static int wide_index(int w, int *kin, int *law, int *hand, int *im, int *ib, int *ih, int *pat)
{
    *pat = w % 8; w /= 8; *ih = w % 3; w /= 3; *ib = w % 3; w /= 3; *im = w % 5; w /= 5;
    *hand = w % 3; w /= 3; *law = w % 2; w /= 2; *kin = w;
    return *law == 1 || *im == 0;
}
static int unit_valid(int u)
{
    int a, b, c, d, e, f, g;
    return u < NMAIN || wide_index(u - NMAIN, &a, &b, &c, &d, &e, &f, &g);
}

/* one cell of the table (c in loop order kin, law, pattern, hand, H) */
static int main_cell(int c, mft_state *st, unit_res *r)
{
    double kc[3] = {0.9, -0.2, 0.6}, bc[2] = {0.2, 1.3}, kh[3] = {1.3, -1.0, 1.3}, bh[2] = {0.2, 1.3};
    int hf = c % 2 + 1, hand = c / 2 % 3, pat = c / 6 % 8, law = c / 48 % 2, kin = c / 96;
    mft_config cfg = mft_config_default();
    mft_model M;
    mft_sweep_info info;
    score sc;
    char msg[160], pname[16];
    int m, n;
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
    {
        mft_result rc = mft_sweep(&M, NULL, st, 512, &n, NULL, &info, NULL);
        if (rc != MFT_OK) { fprintf(stderr, "sweep failed: %s\n", mft_result_string(rc)); return 1; }
    }
    score_cell(&M, st, n, &sc);
    r->meets = n == 34 && sc.has1b && sc.one_open_ok && sc.uni && sc.peak13 && sc.branches && sc.elong_modes == 2 &&
               sc.zero_peak && sc.free_end_zero && sc.second_peak;
    r->nsat = (n == 34) + sc.has1b + sc.one_open_ok + (sc.uni && sc.peak13 && sc.branches) + (sc.elong_modes == 2) +
              (sc.zero_peak && sc.free_end_zero && sc.second_peak);
    r->n = n; r->fail = info.nfailed; r->has1b = sc.has1b;
    snprintf(r->row, sizeof r->row, "| %s | %s | %s | %s | %dπR | %d%s | %d / %d | %s | %.2f | %s / %s / %s | %d | %s / %s / %s | %d/6 |\n",
             kin ? "free ends" : "literal", law ? "chosen, not from the SI" : "Table S1 trilinear", pname, hname[hand], hf, n,
             info.ntwins ? " (twins)" : "", info.nfailed, info.ninadmissible, yesno(sc.has1b), sc.one_open_frac, yesno(sc.uni),
             yesno(sc.peak13), yesno(sc.branches), sc.elong_modes, yesno(sc.zero_peak), yesno(sc.free_end_zero),
             yesno(sc.second_peak), r->nsat);
    snprintf(r->lab, sizeof r->lab, "- %s, %s, %s, %s, H = %d pi R (%d): %s", kin ? "free ends" : "literal",
             law ? "chosen" : "Table S1 trilinear", pname, hname[hand], hf, n, sc.labels);
    snprintf(r->out, sizeof r->out, "%-9s %-8s %s %-5s H=%dpiR: %3d states (failed %d, inadmissible %d, saddles %d, twins %d) 1B %s, %d/6",
             kin ? "free-ends" : "literal", law ? "chosen" : "S1-tri", pname, hname[hand], hf, n, info.nfailed,
             info.ninadmissible, info.nsaddle, info.ntwins, yesno(sc.has1b), r->nsat);
    return 0;
}

/* one cell of the wider scan: the number of stable states (< 0: geometry
 * refused or sweep failed), the single-open fraction, 34 + 1B, failures */
static void wide_cell(int w, mft_state *st, unit_res *r)
{
    double kc[3] = {0.9, -0.2, 0.6}, bc[2] = {0.2, 1.3}, kh[3] = {1.3, -1.0, 1.3}, bh[2] = {0.2, 1.3};
    mft_config cfg = mft_config_default();
    mft_model M;
    mft_sweep_info info;
    int kin, law, hand, im, ib, ih, pat, m, n = 0, one = 0, i, rc;
    (void)wide_index(w, &kin, &law, &hand, &im, &ib, &ih, &pat);
    r->n = -1; r->fr = 0.0; r->h341b = 0; r->fail = 0;
    cfg.n_modules = 4;
    cfg.H_factor = hfs[ih];
    cfg.beta_deg = betas[ib];
    cfg.kinematics = kin ? MFT_KIN_FREE_ENDS : MFT_KIN_LITERAL;
    kh[1] = mids[im];
    if (law == 0) mft_law_trilinear(&cfg.helic_default, kc, bc);
    else mft_law_trilinear(&cfg.helic_default, kh, bh);
    for (m = 0; m < 3; ++m) cfg.connector[m] = (pat >> (2 - m)) & 1 ? MFT_CON_TPC : MFT_CON_SPC;
    for (m = 0; m < 4; ++m)
        cfg.hand[m] = hand && (m % 2) ? (hand == 1 ? MFT_HAND_MIRRORED : MFT_HAND_MIRRORED_Z) : MFT_HAND_STANDARD;
    if (mft_model_init(&M, &cfg, NULL, 0) != MFT_OK) return;
    if ((rc = mft_sweep(&M, NULL, st, 512, &n, NULL, &info, NULL)) != MFT_OK) { r->n = rc; return; }
    r->n = n;
    for (i = 0; i < n; ++i) one += mft_state_open_helical(&M, &st[i]) == 1;
    r->fr = n ? (double)one / n : 0.0;
    r->h341b = n == 34 && mft_state_find(st, n, "1B", &i) == MFT_OK;
    r->fail = info.nfailed;
}

/* compute the units u with u % K == k (the valid ones), in parallel under
 * OpenMP; 0 or 1 (a table cell failed) */
static int compute(unit_res *R, int k, int K, int main_only, int quiet)
{
    int u, bad = 0, nu = main_only ? NMAIN : NUNIT, total = 0, ndone = 0;
    ex_progress pr;
    for (u = 0; u < nu; ++u) total += u % K == k && unit_valid(u);
    ex_progress_begin(&pr, "reading table (cells)", total, quiet);
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 1) reduction(| : bad)
#endif
    for (u = 0; u < nu; ++u) {
        mft_state *st;
        if (u % K != k || !unit_valid(u)) continue;
        st = (mft_state *)malloc(sizeof(mft_state) * 512);
        if (!st) { bad |= 1; continue; }
        if (u < NMAIN) bad |= main_cell(u, st, &R[u]);
        else wide_cell(u - NMAIN, st, &R[u]);
        R[u].done = 1;
        free(st);
#ifdef _OPENMP
#pragma omp critical(reading_table_progress)
#endif
        ex_progress_step(&pr, ++ndone);
    }
    ex_progress_end(&pr);
    return bad;
}

/* The table, the wider scan and the count tables from the units (every
 * one present); stdout gets the per-cell lines. */
static int render(const unit_res *R, const char *out, const char *cout_, int main_only)
{
    int kin, law, pat, hand, hf, c, nmeet = 0, best = 0;
    FILE *f = fopen(out, "w"), *fc;
    if (!f) { fprintf(stderr, "cannot write %s\n", out); return 1; }
    fprintf(f, "| kinematics | helical law | interfaces | hand | H | states | failed / inadmissible | 1B | 1 open helical | slope unimodal / peak 1/3 / branches | elong. modes | defl. zero peak / free-end in zero / 2nd peak | SI statements met |\n");
    fprintf(f, "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (c = 0; c < NMAIN; ++c) {
        fputs(R[c].row, f);
        printf("%s\n", R[c].out);
        nmeet += R[c].meets;
        if (R[c].nsat > best) best = R[c].nsat;
    }
    fprintf(f, "\n%d cells run (2 kinematics x 2 helical laws x 8 interface patterns x 3 handedness patterns x 2 H), %d meet every statement, the best meets %d of 6. "
               "Helical law \"chosen\": trilinear k = [1.3, -1.0, 1.3] N/mm^2, breakpoints [0.2, 1.3] mm, chosen, not from the SI. "
               "Interfaces listed from interface 0 (at the base) to 2; S = SPC, T = TPC; alt-s / alt-z = modules 1 and 3 mirrored in s / in z. "
               "States with an element rotation above pi/2 are inadmissible (counted, not kept). The six statements: 34 states; 1B stable; "
               "most states with one open helical fold; slope unimodal with peak and branches at 1/3, 2/3; elongation bimodal; deflection "
               "zero peak incl. free-end-only states and a secondary peak over [1/8, 5/8].\n",
            NMAIN, nmeet, best);
    if (!main_only) {
        int total = 0;
        double gbest = 0.0;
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
                    double bst = -1.0, bm = 0, bb = 0, bh = 0;
                    int bp = 0, bn = 0, ncell = 0, nmaj = 0, n341b = 0, nfl = 0, im, ib, ih, m;
                    char pn[4];
                    for (im = 0; im < (law ? 5 : 1); ++im)
                        for (ib = 0; ib < 3; ++ib)
                            for (ih = 0; ih < 3; ++ih)
                                for (pat = 0; pat < 8; ++pat) {
                                    const unit_res *r = &R[NMAIN + (((((kin * 2 + law) * 3 + hand) * 5 + im) * 3 + ib) * 3 + ih) * 8 + pat];
                                    if (r->n < 0) continue;
                                    ++ncell;
                                    nmaj += r->fr > 0.5;
                                    n341b += r->h341b;
                                    nfl += r->fail > 0;
                                    if (r->fr > bst) { bst = r->fr; bm = mids[im]; bb = betas[ib]; bh = hfs[ih]; bp = pat; bn = r->n; }
                                }
                    total += ncell;
                    if (bst > gbest) gbest = bst;
                    for (m = 0; m < 3; ++m) pn[m] = (bp >> (2 - m)) & 1 ? 'T' : 'S';
                    pn[3] = 0;
                    if (law)
                        fprintf(f, "| %s, invented trilinear, %s | %d | **%.2f** | m = %.1f, %.0f deg, %.1f pi R, %s | %d | %d | %d | %d |\n",
                                kin ? "free ends" : "literal", hname[hand], ncell, bst, bm, bb, bh, pn, bn, nmaj, n341b, nfl);
                    else
                        fprintf(f, "| %s, Table S1 trilinear, %s | %d | **%.2f** | %.0f deg, %.1f pi R, %s | %d | %d | %d | %d |\n",
                                kin ? "free ends" : "literal", hname[hand], ncell, bst, bb, bh, pn, bn, nmaj, n341b, nfl);
                    printf("wide scan: %s law %d hand %s: %d cells, best single-open fraction %.2f\n", kin ? "free-ends" : "literal",
                           law, hname[hand], ncell, bst);
                }
        fprintf(f, "\n%d cells in the wider scan; the largest single-open fraction anywhere is %.2f.\n", total, gbest);
    }
    fprintf(f, "\nStable-state labels per cell (SI: 34 states including 1B; twins appear twice):\n\n");
    for (c = 0; c < NMAIN; ++c) fprintf(f, "%s\n", R[c].lab);
    fclose(f);
    /* the README's count tables: 192 cells, a cell with failed relaxations flagged */
    fc = cout_ ? fopen(cout_, "w") : NULL;
    if (fc) {
        int nflag = 0;
        for (c = 0; c < NMAIN; ++c) nflag += R[c].fail > 0;
        fprintf(fc, "<!-- written by build/reading_table (make docs); do not edit -->\n");
        fprintf(fc, "Stable states per cell (✓: 1B stable; **†**: some of the 128 relaxations failed, so the count is a lower bound — %d of %d cells).\n\n", nflag, NMAIN);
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
                            fprintf(fc, " %d%s%s |", R[c].n, R[c].has1b ? " ✓" : "", R[c].fail ? " †" : "");
                        }
                    fprintf(fc, "\n");
                }
                fprintf(fc, "\n");
            }
        fclose(fc);
    }
    printf("%d cells, %d meet every statement; table in %s\n", NMAIN, nmeet, out);
    return 0;
}

/* ---- shard files: one record per computed unit, exact (%a) ---- */
static int shard_write(const char *path, const unit_res *R, int k, int K, int main_only)
{
    FILE *f = fopen(path, "w");
    int u;
    if (!f) { fprintf(stderr, "cannot write %s\n", path); return 1; }
    fprintf(f, "mft reading_table shard %d/%d%s\n", k + 1, K, main_only ? " main-only" : "");
    for (u = 0; u < NUNIT; ++u) {
        if (!R[u].done) continue;
        if (u < NMAIN)
            fprintf(f, "M %d %d %d %d %d %d\n%s%s\n%s\n", u, R[u].n, R[u].fail, R[u].has1b, R[u].meets, R[u].nsat, R[u].row,
                    R[u].lab, R[u].out);
        else fprintf(f, "W %d %d %a %d %d\n", u, R[u].n, R[u].fr, R[u].h341b, R[u].fail);
    }
    fprintf(f, "end\n");
    return fclose(f) != 0;
}

/* one line without its newline into buf; 0 at end of file or if too long */
static int read_line(FILE *f, char *buf, int cap, int keep_nl)
{
    size_t L;
    if (!fgets(buf, cap, f)) return 0;
    L = strlen(buf);
    if (L == 0 || buf[L - 1] != '\n') return 0;
    if (!keep_nl) buf[L - 1] = 0;
    return 1;
}

static int shard_read(const char *path, unit_res *R, int *main_only)
{
    FILE *f = fopen(path, "r");
    char line[1400], tag[4];
    int k, K, u, ok = 1, mo;
    if (!f) { fprintf(stderr, "cannot read %s\n", path); return 1; }
    if (!read_line(f, line, sizeof line, 0) || sscanf(line, "mft reading_table shard %d/%d", &k, &K) != 2) {
        fprintf(stderr, "%s: not a reading_table shard (first line)\n", path);
        fclose(f);
        return 1;
    }
    mo = strstr(line, "main-only") != NULL;
    if (*main_only < 0) *main_only = mo;
    else if (*main_only != mo) { fprintf(stderr, "%s: main-only and full shards mixed\n", path); fclose(f); return 1; }
    for (;;) {
        unit_res r;
        memset(&r, 0, sizeof r);
        if (!read_line(f, line, sizeof line, 0)) { ok = 0; break; }
        if (!strcmp(line, "end")) break;
        if (sscanf(line, "%1s %d", tag, &u) != 2 || u < 0 || u >= NUNIT || !unit_valid(u)) { ok = 0; break; }
        if (R[u].done) { fprintf(stderr, "%s: unit %d is also in another shard\n", path, u); fclose(f); return 1; }
        if (tag[0] == 'M' && u < NMAIN) {
            if (sscanf(line, "M %d %d %d %d %d %d", &u, &r.n, &r.fail, &r.has1b, &r.meets, &r.nsat) != 6 ||
                !read_line(f, r.row, sizeof r.row, 1) || !read_line(f, r.lab, sizeof r.lab, 0) ||
                !read_line(f, r.out, sizeof r.out, 0)) { ok = 0; break; }
        } else if (tag[0] == 'W' && u >= NMAIN) {
            char fr[64];
            if (sscanf(line, "W %d %d %63s %d %d", &u, &r.n, fr, &r.h341b, &r.fail) != 5) { ok = 0; break; }
            r.fr = strtod(fr, NULL);
        } else { ok = 0; break; }
        r.done = 1;
        R[u] = r;
    }
    fclose(f);
    if (!ok) fprintf(stderr, "%s: malformed record (line: %.60s)\n", path, line);
    return !ok;
}

int main(int argc, char **argv)
{
    const char *out = "out/reading_table.md", *cout_ = NULL, *shard_path = NULL;
    int k = 0, K = 1, main_only = 0, a = 1, u, st, quiet = 0, iters = 0, i, j;
    unit_res *R = (unit_res *)calloc(NUNIT, sizeof(unit_res));
    clock_t t0 = clock();
    if ((st = ex_check_args(argc, argv,
                            "usage: reading_table [--quiet] [--iterations] [--main-only] [table.md [counts.md]]\n"
                            "       reading_table [--main-only] --shard k/K shard_k.txt   (a share of the cells)\n"
                            "       reading_table --merge table.md counts.md shard_*.txt  (byte-identical to one run)\n",
                            "--quiet --iterations --main-only --merge --shard=")) >= 0) {
        free(R);
        return st;
    }
    if (!R) { fprintf(stderr, "out of memory\n"); return 1; }
    for (i = j = 1; i < argc; ++i) /* --quiet, --iterations anywhere */
        if (!strcmp(argv[i], "--quiet")) quiet = 1;
        else if (!strcmp(argv[i], "--iterations")) iters = 1;
        else argv[j++] = argv[i];
    argc = j;
    if (a < argc && !strcmp(argv[a], "--main-only")) { main_only = 1; ++a; }
    if (a < argc && !strcmp(argv[a], "--merge")) {
        /* --merge table.md counts.md shard...: the output of one run */
        int mo = -1, missing = 0;
        if (argc - a < 4) { fprintf(stderr, "usage: reading_table --merge table.md counts.md shard...\n"); return 1; }
        for (u = a + 3; u < argc; ++u) if (shard_read(argv[u], R, &mo)) return 1;
        for (u = 0; u < (mo ? NMAIN : NUNIT); ++u)
            if (unit_valid(u) && !R[u].done) {
                if (!missing) fprintf(stderr, "merge: unit %d is in no shard (give every shard k/K, k = 1..K)\n", u);
                ++missing;
            }
        if (missing) { fprintf(stderr, "merge: %d units missing\n", missing); return 1; }
        return render(R, argv[a + 1], argv[a + 2], mo);
    }
    if (a < argc && !strcmp(argv[a], "--shard")) {
        /* --shard k/K file: the units u with u % K == k - 1, into file */
        if (a + 2 >= argc || sscanf(argv[a + 1], "%d/%d", &k, &K) != 2 || K < 1 || k < 1 || k > K) {
            fprintf(stderr, "usage: reading_table [--main-only] --shard k/K shard_file (1 <= k <= K)\n");
            return 1;
        }
        --k;
        shard_path = argv[a + 2];
    } else {
        if (a < argc) out = argv[a++];
        if (a < argc) cout_ = argv[a++];
    }
    if (compute(R, k, K, main_only, quiet)) return 1;
    if (shard_path) st = shard_write(shard_path, R, k, K, main_only);
    else st = render(R, out, cout_, main_only);
    printf("%.1f s CPU\n", (double)(clock() - t0) / CLOCKS_PER_SEC);
    if (iters) ex_relax_trace_print(stderr, "reading table");
    free(R);
    return st;
}
