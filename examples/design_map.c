/* design_map.c - the S9 force-controlled design map.
 *
 *   cc -std=c99 -O2 -I. examples/design_map.c -o build/design_map -lm
 *   build/design_map [--quiet] [nb nC [prefix]]   (default 8 x 8, prefix out/design_map)
 *
 * The semi-bistable MFT of Table S1 under the axial force ramp F(t) = 0.8 t N,
 * 0 <= t <= 2 s (Eq. 29), solved dynamically (mft_dynamic) on a grid of
 *   b = cot(beta)        geometric ratio (beta varied, H and l fixed)
 *   C = k_helic / k_c1   stiffness ratio (k_c1 = 0.9 N/mm^2, the first slope
 *                        of the circular law, stays fixed)
 * (docs/DYNAMICS.md; the reading of b and C is in docs/MODEL.md). Table S1
 * itself is b = cot 60 deg = 0.577, C = 1.3/0.9 = 1.44. Writes the axial
 * and radial end displacement at t = 2 s as prefix.csv and prefix.svg (two
 * heat maps, each cell labelled with its fold-state code, free end first).
 */
#if !defined(_WIN32) && !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L
#endif
#define MFT_IMPLEMENTATION
#include "mft.h"
#include "mft_svg.h"

#define B_MIN 0.58 /* b > l/H = 0.573 keeps H2 = l tan(beta) < H */
#define B_MAX 1.60
#define C_MIN 0.25
#define C_MAX 3.00
#define K_C1 0.9

typedef struct cell {
    double b, C, beta_deg, uz, us, theta;
    int    status, steps;
    char   state[8];
} cell;

/* one dynamic ramp at (b, C); the last record kept gives the end state */
static void run_cell(cell *c)
{
    mft_config cfg = mft_config_default();
    mft_dyn_opts o = mft_dyn_opts_default();
    mft_model M;
    mft_dyn_history h;
    int bits[2 * MFT_MAX_MODULES], nb;
    c->beta_deg = atan(1.0 / c->b) * 180.0 / MSVG_PI;
    cfg.beta_deg = c->beta_deg;
    mft_law_linear(&cfg.helic_default, c->C * K_C1);
    c->uz = c->us = c->theta = NAN;
    strcpy(c->state, "-");
    if ((c->status = mft_model_init(&M, &cfg, NULL, 0)) != MFT_OK) return;
    o.t_end = 2.0;
    o.n_out = 40;        /* h_max = 0.05 s */
    o.load_end.Fz = 1.6; /* F(t) = 0.8 t */
    o.dq_max = 1.0;
    o.jacobian = 1;      /* modified Newton first */
    if ((c->status = mft_dyn_history_alloc(&h, &M, MFT_CONTROL_FORCE, o.n_out + 1)) != MFT_OK) return;
    c->status = mft_dynamic(&M, &o, &h, NULL);
    c->steps = h.total_steps;
    if (c->status == MFT_OK && h.count > 0) {
        const mft_dyn_record *r = &h.rec[h.count - 1];
        c->uz = r->end.uz; c->us = r->end.us; c->theta = r->end.theta;
        nb = mft_fold_states(&M, r->x, bits);
        mft_state_label(bits, nb, c->state);
    }
    mft_dyn_history_free(&h);
}

static void panel(msvg *g, const cell *cs, int nb, int nc, int which, double px, const char *title, const char *unit)
{
    msvg_plot p;
    double db = nb > 1 ? (B_MAX - B_MIN) / (nb - 1) : 0.1, dc = nc > 1 ? (C_MAX - C_MIN) / (nc - 1) : 0.1;
    double lo = HUGE_VAL, hi = -HUGE_VAL, v[64 * 64];
    const char *lab[64 * 64];
    int i;
    for (i = 0; i < nb * nc; ++i) {
        v[i] = which ? cs[i].us : cs[i].uz;
        lab[i] = cs[i].state;
        msvg_grow(&lo, &hi, v[i]);
    }
    msvg_plot_begin(&p, g, px, 90, 380, 380, B_MIN - db / 2, B_MAX + db / 2, C_MIN - dc / 2, C_MAX + dc / 2,
                    "geometric ratio b = cot &#946; [-]", "stiffness ratio C = k_helic / k_c1 [-]", title);
    msvg_heatmap(&p, nb, nc, v, lo, hi, 0, lab);
    {
        /* Table S1's cell: an open diamond around the cell label, so the label stays readable */
        msvg_style d = msvg_mark(MSVG_MARK_DIAMOND, "white", 15.0);
        d.fill = "none";
        d.width = 2.0;
        msvg_point(&p, 1.0 / tan(60.0 * MSVG_PI / 180.0), 1.3 / K_C1, d);
    }
    msvg_colorbar(&p, lo, hi, 0, unit);
    msvg_plot_end(&p);
}

int main(int argc, char **argv)
{
    int quiet = ex_has_flag(argc, argv, "--quiet"), nb = 8, nc = 8, i, j, nfail = 0, na = 0;
    const char *prefix = "out/design_map", *pos[3];
    char path[600];
    cell *cs;
    ex_progress prog;
    FILE *f;
    msvg g;
    static const char usage[] = "usage: design_map [--quiet] [nb nC [prefix]]   (nb, nC in 1..64; default 8 8 out/design_map)\n";
    if ((i = ex_check_args(argc, argv, usage, "--quiet")) >= 0) return i;
    for (i = 1; i < argc; ++i)
        if (strcmp(argv[i], "--quiet") && na < 3) pos[na++] = argv[i];
    if (na >= 1) nb = atoi(pos[0]);
    if (na >= 2) nc = atoi(pos[1]);
    if (na >= 3) prefix = pos[2];
    if (nb < 1 || nc < 1 || nb > 64 || nc > 64) { fputs(usage, stderr); return 2; }
    if (na < 3 && !ex_mkdir_p("out")) return 1;
    cs = (cell *)calloc((size_t)nb * nc, sizeof *cs);
    if (!cs) return 1;

    printf("S9 design map: Table S1 MFT, F(t) = 0.8 t N, t in [0, 2] s, %d x %d grid\n", nb, nc);
    ex_progress_begin(&prog, "design map", nb * nc, quiet);
    for (i = 0; i < nb; ++i)
        for (j = 0; j < nc; ++j) {
            cell *c = &cs[i * nc + j];
            c->b = nb > 1 ? B_MIN + (B_MAX - B_MIN) * i / (nb - 1) : B_MIN;
            c->C = nc > 1 ? C_MIN + (C_MAX - C_MIN) * j / (nc - 1) : C_MIN;
            run_cell(c);
            if (c->status != MFT_OK) ++nfail;
            ex_progress_step(&prog, i * nc + j + 1);
        }
    ex_progress_end(&prog);
    for (i = 0; i < nb * nc; ++i)
        printf("b = %.3f (beta = %5.2f deg)  C = %.3f : uz = %7.3f mm  us = %7.3f mm  state %-3s %s\n", cs[i].b,
               cs[i].beta_deg, cs[i].C, cs[i].uz, cs[i].us, cs[i].state, cs[i].status == MFT_OK ? "" : mft_result_string(cs[i].status));

    snprintf(path, sizeof path, "%.500s.csv", prefix);
    if (!(f = fopen(path, "w"))) { fprintf(stderr, "cannot write %s\n", path); free(cs); return 1; }
    fprintf(f, "b,beta_deg,C,k_helic,status,uz_end,us_end,theta_end,state,steps\n");
    for (i = 0; i < nb * nc; ++i)
        fprintf(f, "%.6f,%.6f,%.6f,%.6f,%d,%.9g,%.9g,%.9g,%s,%d\n", cs[i].b, cs[i].beta_deg, cs[i].C, cs[i].C * K_C1,
                cs[i].status, cs[i].uz, cs[i].us, cs[i].theta, cs[i].state, cs[i].steps);
    fclose(f);
    printf("wrote %s\n", path);

    snprintf(path, sizeof path, "%.500s.svg", prefix);
    if (!msvg_open(&g, path, 1120, 560)) { fprintf(stderr, "cannot write %s\n", path); free(cs); return 1; }
    msvg_title(&g, "S9 force-controlled design map: Table S1 MFT, F(t) = 0.8 t N, end displacement at t = 2 s (F = 1.6 N)",
               "cell label: fold states at t = 2 s (S11 code, free end first; 2AA = all circular folds open); "
               "white diamond outline: Table S1 (b = 0.577, C = 1.44); grey n/c: the run did not converge");
    panel(&g, cs, nb, nc, 0, 90, "axial end displacement u_z", "u_z at t = 2 s [mm]");
    panel(&g, cs, nb, nc, 1, 640, "radial end displacement u_s", "u_s at t = 2 s [mm]");
    if (!msvg_close(&g)) { fprintf(stderr, "cannot write %s\n", path); free(cs); return 1; }
    printf("wrote %s; %d of %d cells did not converge\n", path, nfail, nb * nc);
    free(cs);
    return nfail == nb * nc ? 1 : 0;
}
