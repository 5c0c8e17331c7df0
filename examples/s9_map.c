/* S9 displacement-controlled stability map at b = cot(beta) = 0.58 (beta =
 * 60 deg) for the Table S1 semi-bistable MFT (N = 6, linear helical law,
 * trilinear circular law, SPC/TPC alternating, H = 2 pi R), stiffness ratio
 * C = k_helic / 0.9 (k_helic varied, circular law fixed).
 *
 * At each prescribed end displacement uz (MFT_CONTROL_DISP) every distinct
 * equilibrium found from
 *   (a) the 2^(N-1) circular fold-state seeds (helical folds closed: with a
 *       linear helical law a helical fold has no open phase), and
 *   (b) the equilibria of the previous uz (continuation),
 * and (c) deflated Newton (mft_newton_deflated) from every fold-state seed
 * with all roots found so far at that uz,
 * by plain Newton (relax = 0, no_fallback = 1, so unstable equilibria are
 * found too; a fold-state seed on which it fails is first relaxed unloaded
 * and then solved again by plain Newton), classified with mft_stability. No arclength:
 * branches that neither seeds nor deflation reach are missed (docs/STUDIES.md §6).
 *
 *   cc -O2 -I.. s9_map.c -lm && ./a.out [outdir]
 * Writes s9_map.csv and s9_map.svg. */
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
#include "../mft.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define NU 33
#define NC 5
#define MAXEQ 96

typedef struct eq { double x[MFT_STATE_MAX_X + 1]; int stable; double force; char label[20]; } eq;

static double qd(const double *a, const double *b, int n)
{
    double d = 0.0;
    int i;
    for (i = 0; i < n; ++i) if (fabs(a[i] - b[i]) > d) d = fabs(a[i] - b[i]);
    return d;
}

/* Admissible: every element rotation within 1 rad (beyond, the rigid
 * elements would pass through each other and tan(phi) in Eq. 15 runs off)
 * and no contact gap below -1e-3 mm. */
static int admissible(const mft_model *M, const double *x)
{
    int m, j;
    for (m = 0; m < M->N; ++m) {
        double w[2];
        if (fabs(x[3 * m + 1]) > 1.0 || fabs(x[3 * m + 2]) > 1.0) return 0;
        mft_module_elongations(M, x, m, w);
        if (w[1] < -1e-3) return 0;
    }
    for (j = 0; j + 1 < M->N; ++j) {
        double w[4];
        int np = mft_connector_elongations(M, x, j, w), p;
        for (p = 0; p < 2 * np; ++p) if (w[p] < -1e-3) return 0;
    }
    return 1;
}

int main(int argc, char **argv)
{
    const char *dir = argc > 1 ? argv[1] : "out";
    (void)ex_mkdir(dir); /* default output directory out/ (exists -> fine) */
    static const double Cs[NC] = {0.5, 1.0, 1.3 / 0.9, 2.0, 4.0};
    static eq found[NC][NU][MAXEQ];
    static int nfound[NC][NU];
    char path[512], msg[160];
    int ic, iu, k, totfail = 0, totsolve = 0, ndefl = 0, ndeflnew = 0, nrej = 0;
    double fmin = 1e300, fmax = -1e300, umax = 8.0;
    clock_t t0 = clock();
    FILE *f;
    snprintf(path, sizeof path, "%s/s9_map.csv", dir);
    f = fopen(path, "w");
    if (!f) return 1;
    fprintf(f, "C,k_helic,uz,index,label,stable,reaction,min_eig,source\n");
    for (ic = 0; ic < NC; ++ic) {
        mft_config cfg = mft_config_default();
        mft_model M;
        int nx, ncomb;
        mft_law_linear(&cfg.helic_default, 0.9 * Cs[ic]);
        if (mft_model_init(&M, &cfg, msg, sizeof msg) != MFT_OK) { fprintf(stderr, "%s\n", msg); return 1; }
        nx = mft_model_nx(&M, MFT_CONTROL_DISP);
        ncomb = 1 << (M.N - 1);
        for (iu = 0; iu < NU; ++iu) {
            /* uz = 0 itself lies inside the contact smoothing (the unloaded
             * tube already has uz ~ 2e-4 mm from eps): start at 0.02 mm */
            double uz = iu == 0 ? 0.02 : umax * iu / (NU - 1);
            mft_load ld;
            int nseed = ncomb + (iu > 0 ? nfound[ic][iu - 1] : 0), s;
            memset(&ld, 0, sizeof ld);
            ld.control = MFT_CONTROL_DISP;
            ld.uz = uz;
            nfound[ic][iu] = 0;
            for (s = 0; s < nseed; ++s) {
                double x[MFT_STATE_MAX_X + 1];
                mft_newton_opts o = mft_newton_opts_default();
                mft_solve_info inf;
                mft_stability_info si;
                int bits[64], dup = 0, j;
                memset(x, 0, sizeof x);
                if (s < ncomb) {
                    unsigned long long code = 0;
                    for (j = 0; j + 1 < M.N; ++j)
                        if ((s >> j) & 1) code |= 1ULL << (2 * M.N - 2 - mft_fold_bit_circular(&M, j));
                    mft_sweep_seed(&M, code, x);
                    x[nx - 1] = 0.0;
                } else memcpy(x, found[ic][iu - 1][s - ncomb].x, sizeof(double) * (size_t)nx);
                o.relax = 0; o.no_fallback = 1; o.max_iter = 80; o.tol_res = 1e-7;
                ++totsolve;
                {
                    double x0[MFT_STATE_MAX_X + 1];
                    memcpy(x0, x, sizeof x0);
                    if (mft_newton(&M, &ld, x, &o, &inf, NULL) != MFT_OK) {
                        /* a fold-state seed can sit on the degenerate contact
                         * point (w0 gradient 0 at q = 0): retry it once with
                         * the core's relaxation fallback (lands on a stable
                         * equilibrium); continuation seeds get plain Newton only */
                        if (s >= ncomb) { ++totfail; continue; }
                        memcpy(x, x0, sizeof x0);
                        x[nx - 1] = 0.0;
                        (void)mft_relax_stable(&M, NULL, x, NULL, NULL, NULL); /* unloaded, force control */
                        x[nx - 1] = 0.0;
                        if (mft_newton(&M, &ld, x, &o, &inf, NULL) != MFT_OK) { ++totfail; continue; }
                    }
                }
                if (!admissible(&M, x)) { ++nrej; continue; }
                for (j = 0; j < nfound[ic][iu]; ++j) if (qd(found[ic][iu][j].x, x, M.nq) < 1e-5) dup = 1;
                if (dup || nfound[ic][iu] >= MAXEQ) continue;
                if (mft_stability(&M, &ld, x, &si, NULL, NULL) != MFT_OK) continue;
                {
                    eq *e = &found[ic][iu][nfound[ic][iu]++];
                    int nb = mft_fold_states(&M, x, bits);
                    memcpy(e->x, x, sizeof(double) * (size_t)nx);
                    e->stable = si.stable;
                    e->force = -x[nx - 1];
                    mft_state_label(bits, nb, e->label);
                    if (e->force < fmin) fmin = e->force;
                    if (e->force > fmax) fmax = e->force;
                    fprintf(f, "%.6g,%.6g,%.6g,%d,%s,%d,%.9g,%.6g,%s\n", Cs[ic], 0.9 * Cs[ic], uz, nfound[ic][iu] - 1,
                            e->label, e->stable, e->force, si.min_eig, s < ncomb ? "seed" : "continuation");
                }
            }
            /* deflation: from every fold-state seed, Newton on the deflated
             * residual with all roots found so far at this uz */
            for (s = 0; s < ncomb && nfound[ic][iu] < MAXEQ; ++s) {
                double x[MFT_STATE_MAX_X + 1], roots[MAXEQ * (MFT_STATE_MAX_X + 1)];
                mft_newton_opts o = mft_newton_opts_default();
                mft_solve_info inf;
                mft_stability_info si;
                unsigned long long code = 0;
                int j, dup = 0, bits[64];
                for (j = 0; j < nfound[ic][iu]; ++j) memcpy(roots + (size_t)j * (MFT_STATE_MAX_X + 1), found[ic][iu][j].x, sizeof(double) * (size_t)nx);
                for (j = 0; j + 1 < M.N; ++j)
                    if ((s >> j) & 1) code |= 1ULL << (2 * M.N - 2 - mft_fold_bit_circular(&M, j));
                memset(x, 0, sizeof x);
                mft_sweep_seed(&M, code, x);
                x[nx - 1] = 0.0;
                o.max_iter = 80; o.tol_res = 1e-7;
                ++totsolve; ++ndefl;
                if (mft_newton_deflated(&M, &ld, x, roots, nfound[ic][iu], MFT_STATE_MAX_X + 1, &o, &inf) != MFT_OK) { ++totfail; continue; }
                if (!admissible(&M, x)) { ++nrej; continue; }
                for (j = 0; j < nfound[ic][iu]; ++j) if (qd(found[ic][iu][j].x, x, M.nq) < 1e-5) dup = 1;
                if (dup) continue;
                if (mft_stability(&M, &ld, x, &si, NULL, NULL) != MFT_OK) continue;
                {
                    eq *e = &found[ic][iu][nfound[ic][iu]++];
                    int nb = mft_fold_states(&M, x, bits);
                    memcpy(e->x, x, sizeof(double) * (size_t)nx);
                    e->stable = si.stable;
                    e->force = -x[nx - 1];
                    mft_state_label(bits, nb, e->label);
                    if (e->force < fmin) fmin = e->force;
                    if (e->force > fmax) fmax = e->force;
                    ++ndeflnew;
                    fprintf(f, "%.6g,%.6g,%.6g,%d,%s,%d,%.9g,%.6g,deflation\n", Cs[ic], 0.9 * Cs[ic], uz, nfound[ic][iu] - 1,
                            e->label, e->stable, e->force, si.min_eig);
                }
            }
        }
        {
            int ns = 0, nu = 0;
            for (iu = 0; iu < NU; ++iu)
                for (k = 0; k < nfound[ic][iu]; ++k) { if (found[ic][iu][k].stable) ++ns; else ++nu; }
            printf("C = %.3f (k_helic = %.3f): %d stable and %d unstable equilibria over %d displacements\n", Cs[ic],
                   0.9 * Cs[ic], ns, nu, NU);
        }
    }
    fclose(f);
    printf("%d converged equilibria rejected as inadmissible (|phi| > 1 rad or a gap < -1e-3 mm)\n", nrej);
    printf("%d Newton solves, %d did not converge; deflation: %d runs, %d new equilibria; %.1f s\n", totsolve, totfail,
           ndefl, ndeflnew, (double)(clock() - t0) / CLOCKS_PER_SEC);
    /* picture: one panel per C, reaction force vs prescribed displacement */
    snprintf(path, sizeof path, "%s/s9_map.svg", dir);
    f = fopen(path, "w");
    if (!f) return 1;
    {
        int W = 3 * 400 + 60, Hh = 2 * 340 + 40;
        double pad = 0.05 * (fmax - fmin + 1e-9);
        fmin -= pad; fmax += pad;
        fprintf(f, "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" font-family=\"Helvetica,Arial\">\n<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n", W, Hh);
        fprintf(f, "<text x=\"10\" y=\"18\" font-size=\"13\">S9 displacement-controlled map, b = 0.58 (beta = 60 deg), Table S1 MFT N = 6: reaction force [N] vs end displacement [mm]; filled blue = stable, red ring = unstable</text>\n");
        for (ic = 0; ic < NC; ++ic) {
            int ox = 50 + 400 * (ic % 3), oy = 40 + 340 * (ic / 3), pw = 360, ph = 290;
            fprintf(f, "<rect x=\"%d\" y=\"%d\" width=\"%d\" height=\"%d\" fill=\"none\" stroke=\"#444\"/>\n", ox, oy, pw, ph);
            fprintf(f, "<text x=\"%d\" y=\"%d\" font-size=\"12\">C = %.3g</text>\n", ox + 5, oy + 14, Cs[ic]);
            if (fmin < 0 && fmax > 0) {
                double yz = oy + ph * (fmax - 0.0) / (fmax - fmin);
                fprintf(f, "<line x1=\"%d\" y1=\"%.1f\" x2=\"%d\" y2=\"%.1f\" stroke=\"#bbb\" stroke-dasharray=\"3,3\"/>\n", ox, yz, ox + pw, yz);
            }
            for (iu = 0; iu < NU; ++iu)
                for (k = 0; k < nfound[ic][iu]; ++k) {
                    eq *e = &found[ic][iu][k];
                    double px = ox + pw * (iu == 0 ? 0.02 / umax : (double)iu / (NU - 1)), py = oy + ph * (fmax - e->force) / (fmax - fmin);
                    if (e->stable) fprintf(f, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"2.2\" fill=\"#1f5fbf\"/>\n", px, py);
                    else fprintf(f, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"2.8\" fill=\"none\" stroke=\"#d03020\" stroke-width=\"1.2\"/>\n", px, py);
                }
            fprintf(f, "<text x=\"%d\" y=\"%d\" font-size=\"10\">0</text><text x=\"%d\" y=\"%d\" font-size=\"10\" text-anchor=\"end\">%.0f mm</text>\n",
                    ox, oy + ph + 13, ox + pw, oy + ph + 13, umax);
            if (ic % 3 == 0)
                fprintf(f, "<text x=\"%d\" y=\"%d\" font-size=\"10\" text-anchor=\"end\">%.2f</text><text x=\"%d\" y=\"%d\" font-size=\"10\" text-anchor=\"end\">%.2f</text>\n",
                        ox - 3, oy + 8, fmax, ox - 3, oy + ph, fmin);
            fprintf(f, "<text x=\"%d\" y=\"%d\" font-size=\"10\" text-anchor=\"middle\">prescribed u_z [mm]</text>\n", ox + pw / 2, oy + ph + 13);
        }
        fprintf(f, "</svg>\n");
    }
    fclose(f);
    printf("wrote %s/s9_map.csv and s9_map.svg\n", dir);
    return 0;
}
