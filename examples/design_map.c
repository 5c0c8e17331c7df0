/* examples/design_map.c - the S9 force-controlled design map (issue 3).
 *
 * The semi-bistable MFT of Table S1 under the axial force ramp F(t) = 0.8 t N,
 * 0 <= t <= 2 s (Eq. 29), solved dynamically (mft_dynamic) on a grid of
 *   b = cot(beta)        (geometric ratio; beta varied, H and l fixed)
 *   C = k_helic / k_c1   (stiffness ratio; k_c1 = 0.9 N/mm^2 the first slope of
 *                         the circular law, which stays fixed)
 * (docs/DYNAMICS.md). Table S1 itself is b = cot 60 deg = 0.577, C = 1.3/0.9.
 * Writes the axial and radial end displacement at t = 2 s as CSV and as an SVG
 * picture with two heat maps; each cell is labelled with its fold-state code
 * (S11 labels, free end first) so the deformation mode of each region shows.
 *
 * Build: cc -std=c99 -O2 -I. examples/design_map.c -o design_map -lm
 * Run:   ./design_map [nb nC [prefix]]     (default 8 x 8, prefix "design_map")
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
#include "mft.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define B_MIN 0.58  /* b > l/H = 0.573 keeps H2 = l tan(beta) < H */
#define B_MAX 1.60
#define C_MIN 0.25
#define C_MAX 3.00
#define K_C1  0.9   /* first slope of the Table S1 circular law [N/mm^2] */

typedef struct cell {
    double b, C, beta_deg, uz, us, theta;
    int    status, steps;
    char   state[8];
} cell;

static int jac = 1;

static int run_cell(cell *c)
{
    mft_config cfg = mft_config_default();
    mft_model M;
    mft_dyn_opts o = mft_dyn_opts_default();
    mft_dyn_history h;
    char msg[160];
    int st, bits[2 * MFT_MAX_MODULES], nb;
    cfg.beta_deg = atan(1.0 / c->b) * 180.0 / 3.14159265358979323846;
    mft_law_linear(&cfg.helic_default, c->C * K_C1);
    c->beta_deg = cfg.beta_deg;
    st = mft_model_init(&M, &cfg, msg, sizeof msg);
    if (st != MFT_OK) { c->status = st; return st; }
    o.t_end = 2.0;
    o.n_out = 40;            /* h_max = 0.05 s */
    o.load_end.Fz = 1.6;     /* F(t) = 0.8 t */
    o.rho_inf = 0.0;         /* (default) rho_inf = 0: snap-through ringing annihilated once h >> period */
    o.dq_max = 1.0;          /* a step may move a coordinate by at most 1 (rad or mm) */
    o.jacobian = jac;        /* 1: modified Newton first (exact Jacobian as the fallback) */
    if (mft_dyn_history_alloc(&h, &M, MFT_CONTROL_FORCE, o.n_out + 1) != MFT_OK) { c->status = MFT_ERR_NOMEM; return c->status; }
    st = mft_dynamic(&M, &o, &h);
    c->status = st;
    c->steps = h.total_steps;
    if (h.count > 0) { /* the last record kept (t = 2 s, or where a failed run stopped) */
        const mft_dyn_record *r = &h.rec[h.count - 1];
        c->uz = r->end.uz; c->us = r->end.us; c->theta = r->end.theta;
        nb = mft_fold_states(&M, r->x, bits);
        mft_state_label(bits, nb, c->state);
    } else strcpy(c->state, "-");
    mft_dyn_history_free(&h);
    return st;
}

/* viridis-like colour ramp through five anchors */
static void colour(double t, int rgb[3])
{
    static const double a[5][3] = {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
    int i, k;
    double u;
    if (!(t >= 0.0)) t = 0.0;
    if (t > 1.0) t = 1.0;
    i = (int)(t * 4.0);
    if (i > 3) i = 3;
    u = t * 4.0 - i;
    for (k = 0; k < 3; ++k) rgb[k] = (int)(a[i][k] + u * (a[i + 1][k] - a[i][k]) + 0.5);
}

static void panel(FILE *f, const cell *g, int nb, int nc, int which, double x0, double y0, double w, double hgt,
                  const char *title)
{
    double lo = HUGE_VAL, hi = -HUGE_VAL, cw = w / nb, ch = hgt / nc;
    int i, j, k;
    for (i = 0; i < nb * nc; ++i) {
        double v = which ? g[i].us : g[i].uz;
        if (g[i].status != MFT_OK) continue;
        if (v < lo) lo = v;
        if (v > hi) hi = v;
    }
    if (!(hi > lo)) { hi = lo + 1.0; }
    fprintf(f, "<text x='%.1f' y='%.1f' font-size='15' font-weight='bold'>%s</text>\n", x0, y0 - 12, title);
    for (i = 0; i < nb; ++i)
        for (j = 0; j < nc; ++j) {
            const cell *c = &g[i * nc + j];
            double v = which ? c->us : c->uz, cx = x0 + i * cw, cy = y0 + (nc - 1 - j) * ch;
            int rgb[3];
            if (c->status != MFT_OK) {
                fprintf(f, "<rect x='%.1f' y='%.1f' width='%.1f' height='%.1f' fill='#bbbbbb' stroke='white'/>\n", cx, cy, cw, ch);
                fprintf(f, "<text x='%.1f' y='%.1f' font-size='9' text-anchor='middle'>fail</text>\n", cx + cw / 2, cy + ch / 2 + 3);
                continue;
            }
            colour((v - lo) / (hi - lo), rgb);
            fprintf(f, "<rect x='%.1f' y='%.1f' width='%.1f' height='%.1f' fill='rgb(%d,%d,%d)' stroke='white' stroke-width='0.5'/>\n",
                    cx, cy, cw, ch, rgb[0], rgb[1], rgb[2]);
            fprintf(f, "<text x='%.1f' y='%.1f' font-size='9' text-anchor='middle' fill='%s'>%s</text>\n", cx + cw / 2,
                    cy + ch / 2 - 2, (v - lo) / (hi - lo) > 0.6 ? "black" : "white", c->state);
            fprintf(f, "<text x='%.1f' y='%.1f' font-size='8' text-anchor='middle' fill='%s'>%.2f</text>\n", cx + cw / 2,
                    cy + ch / 2 + 9, (v - lo) / (hi - lo) > 0.6 ? "black" : "white", v);
        }
    /* axes */
    for (i = 0; i < nb; ++i)
        fprintf(f, "<text x='%.1f' y='%.1f' font-size='10' text-anchor='middle'>%.2f</text>\n", x0 + (i + 0.5) * cw, y0 + hgt + 14, g[i * nc].b);
    for (j = 0; j < nc; ++j)
        fprintf(f, "<text x='%.1f' y='%.1f' font-size='10' text-anchor='end'>%.2f</text>\n", x0 - 4, y0 + (nc - 1 - j + 0.5) * ch + 3, g[j].C);
    fprintf(f, "<text x='%.1f' y='%.1f' font-size='12' text-anchor='middle'>geometric ratio b = cot(beta)</text>\n", x0 + w / 2, y0 + hgt + 32);
    fprintf(f, "<text x='%.1f' y='%.1f' font-size='12' text-anchor='middle' transform='rotate(-90 %.1f %.1f)'>stiffness ratio C = k_helic / k_c1</text>\n",
            x0 - 38, y0 + hgt / 2, x0 - 38, y0 + hgt / 2);
    /* colour bar */
    for (k = 0; k < 50; ++k) {
        int rgb[3];
        colour(k / 49.0, rgb);
        fprintf(f, "<rect x='%.1f' y='%.1f' width='14' height='%.2f' fill='rgb(%d,%d,%d)'/>\n", x0 + w + 12, y0 + hgt - (k + 1) * hgt / 50, hgt / 50 + 0.3, rgb[0], rgb[1], rgb[2]);
    }
    fprintf(f, "<text x='%.1f' y='%.1f' font-size='10'>%.2f mm</text>\n", x0 + w + 30, y0 + 8, hi);
    fprintf(f, "<text x='%.1f' y='%.1f' font-size='10'>%.2f mm</text>\n", x0 + w + 30, y0 + hgt, lo);
}

int main(int argc, char **argv)
{
    int nb = argc > 1 ? atoi(argv[1]) : 8, nc = argc > 2 ? atoi(argv[2]) : 8, i, j, nfail = 0;
    const char *prefix = argc > 3 ? argv[3] : "out/design_map";
    if (argc <= 3) (void)ex_mkdir("out");
    char path[512];
    cell *g;
    FILE *f;
    clock_t t0 = clock();
    if (nb < 1 || nc < 1 || nb > 64 || nc > 64) { fprintf(stderr, "usage: design_map [nb nC [prefix]] (1..64)\n"); return 2; }
    g = (cell *)calloc((size_t)nb * nc, sizeof *g);
    if (!g) return 1;
    printf("S9 design map: Table S1 MFT, F(t) = 0.8 t N, t in [0, 2] s, %d x %d grid\n", nb, nc);
    for (i = 0; i < nb; ++i)
        for (j = 0; j < nc; ++j) {
            cell *c = &g[i * nc + j];
            c->b = nb > 1 ? B_MIN + (B_MAX - B_MIN) * i / (nb - 1) : B_MIN;
            c->C = nc > 1 ? C_MIN + (C_MAX - C_MIN) * j / (nc - 1) : C_MIN;
            if (run_cell(c) != MFT_OK) ++nfail;
            printf("[%3d/%3d] b = %.3f (beta = %5.2f deg)  C = %.3f : uz = %7.3f mm  us = %7.3f mm  state %s  %s\n",
                   i * nc + j + 1, nb * nc, c->b, c->beta_deg, c->C, c->uz, c->us, c->state,
                   c->status == MFT_OK ? "" : mft_result_string(c->status));
            fflush(stdout);
        }
    sprintf(path, "%.500s.csv", prefix);
    f = fopen(path, "w");
    if (!f) { fprintf(stderr, "cannot write %s\n", path); free(g); return 1; }
    fprintf(f, "b,beta_deg,C,k_helic,status,uz_end,us_end,theta_end,state,steps\n");
    for (i = 0; i < nb * nc; ++i)
        fprintf(f, "%.6f,%.6f,%.6f,%.6f,%d,%.9g,%.9g,%.9g,%s,%d\n", g[i].b, g[i].beta_deg, g[i].C, g[i].C * K_C1,
                g[i].status, g[i].uz, g[i].us, g[i].theta, g[i].state, g[i].steps);
    fclose(f);
    printf("wrote %s\n", path);
    sprintf(path, "%.500s.svg", prefix);
    f = fopen(path, "w");
    if (!f) { fprintf(stderr, "cannot write %s\n", path); free(g); return 1; }
    {
        double W = 1060, Hh = 560, pw = 380, ph = 380;
        fprintf(f, "<svg xmlns='http://www.w3.org/2000/svg' width='%.0f' height='%.0f' font-family='sans-serif'>\n", W, Hh);
        fprintf(f, "<rect width='100%%' height='100%%' fill='white'/>\n");
        fprintf(f, "<text x='20' y='28' font-size='16'>S9 force-controlled design map: Table S1 semi-bistable MFT, F(t) = 0.8 t N, end displacement at t = 2 s (F = 1.6 N)</text>\n");
        fprintf(f, "<text x='20' y='48' font-size='11'>cell label: fold states (S11 code, free end first; 2AA = all circular folds open, 000 = all closed); Table S1: b = 0.577, C = 1.44</text>\n");
        panel(f, g, nb, nc, 0, 90, 100, pw, ph, "axial end displacement u_z [mm]");
        panel(f, g, nb, nc, 1, 600, 100, pw, ph, "radial end displacement u_s [mm]");
        fprintf(f, "</svg>\n");
    }
    fclose(f);
    printf("wrote %s; %d of %d cells failed; %.1f s CPU\n", path, nfail, nb * nc, (double)(clock() - t0) / CLOCKS_PER_SEC);
    free(g);
    return nfail == nb * nc ? 1 : 0;
}
