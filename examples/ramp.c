/* ramp.c - the mft.h main demo (`make demo`): the Table S1 semi-bistable MFT
 * under a quasi-static axial force ramp.
 *
 *   cc -std=c99 -O2 -I. examples/ramp.c -o build/ramp -lm
 *   build/ramp [--steps N] [--force F] [--out DIR] [--quiet] [--help]
 *
 * The default structure (mft_config_default() = Table S1: N = 6 modules,
 * R = 2 mm, l = 3.6 mm, beta = 60 deg, H = 2 pi R, connectors SPC, TPC, SPC,
 * TPC, SPC) is loaded from F = 0 to F in N steps (default 32). F defaults
 * to 1.6 N, the terminal force of S9, raised to 1.4 times the snap force
 * derived by hand when that is higher, so that the ramp passes the snap. The program prints one row per step, finds
 * where the circular folds snap open and compares it with the snap force
 * derived by hand from the fold law, and writes into DIR (default out/):
 *   ramp.csv           the history (mft_history_write_csv)
 *   ramp_curve.svg     end force against axial end displacement
 *   ramp_planar.svg    the deformed planar development at up to four loads
 *   ramp_cylinder.svg  the development wrapped on the cylinder (s -> s/R)
 */
#if !defined(_WIN32) && !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L
#endif
#define MFT_IMPLEMENTATION
#include "mft.h"
#include "mft_svg.h"

#define MAXBITS (2 * MFT_MAX_MODULES)

/* force against end displacement: closed branch, the snap (a jump between
 * equilibria, not a path: dotted), open branch; the hand-derived snap force */
static int write_curve(const char *path, const mft_model *M, const mft_history *h, int snap, double F_hand)
{
    msvg g;
    msvg_plot p;
    double u0 = 0.0, u1 = -HUGE_VAL, f0 = 0.0, f1 = F_hand, ju[2], jf[2];
    int i, n_unstable = 0;
    for (i = 0; i < h->count; ++i) { msvg_grow(&u0, &u1, h->rec[i].end.uz); msvg_grow(&f0, &f1, h->rec[i].load.Fz); }
    msvg_nice_range(&u0, &u1, 6);
    msvg_nice_range(&f0, &f1, 5);
    if (!msvg_open(&g, path, 700, 480)) return 0;
    msvg_title(&g, "Force-controlled ramp of the Table S1 MFT", "one marker per load step; stability by the constrained reduced Hessian");
    msvg_plot_begin(&p, &g, 80, 70, 580, 340, u0, u1, f0, f1, "axial end displacement u_z [mm]", "axial end force F [N]", NULL);
    msvg_zero_lines(&p);
    msvg_hline(&p, F_hand, msvg_dashed("#2a8a2a", 1.2), "");
    /* consecutive steps joined: solid along a branch (blue: all circular
     * folds closed, red: some open), dotted where folds snap open between
     * two steps (a jump, not an equilibrium path) */
    for (i = 1; i < h->count; ++i) {
        int n0 = msvg_mft_open_circular(M, h->rec[i - 1].x), n1 = msvg_mft_open_circular(M, h->rec[i].x);
        ju[0] = h->rec[i - 1].end.uz; jf[0] = h->rec[i - 1].load.Fz;
        ju[1] = h->rec[i].end.uz; jf[1] = h->rec[i].load.Fz;
        msvg_curve(&p, ju, jf, 2, n1 > n0 ? msvg_dotted("#555", 1.5) : msvg_solid(n1 ? MSVG_COL_OPEN : MSVG_COL_CLOSED, 2.0));
    }
    if (snap > 0)
        msvg_label(&p, h->rec[snap - 1].end.uz, h->rec[snap - 1].load.Fz, 8, 16, 11, "start", "#333",
                   "first snap: u_z jumps %.2f &#8594; %.2f mm", h->rec[snap - 1].end.uz, h->rec[snap].end.uz);
    for (i = 0; i < h->count; ++i) {
        const mft_record *r = &h->rec[i];
        const char *c = msvg_mft_open_circular(M, r->x) ? MSVG_COL_OPEN : MSVG_COL_CLOSED;
        msvg_point(&p, r->end.uz, r->load.Fz, msvg_mark(r->stable == 0 ? MSVG_MARK_CIRCLE : MSVG_MARK_DOT, c, 2.8));
        n_unstable += r->stable == 0;
    }
    p.legend_at = MSVG_LEGEND_BOTTOM_RIGHT;
    msvg_legend(&p, msvg_solid(MSVG_COL_CLOSED, 2.0), "all circular folds closed");
    msvg_legend(&p, msvg_solid(MSVG_COL_OPEN, 2.0), "circular folds open (some or all)");
    msvg_legend(&p, msvg_dotted("#555", 1.5), "snap-through (jump between steps)");
    msvg_legend(&p, msvg_mark(MSVG_MARK_DOT, "#555", 2.8), "stable load step");
    if (n_unstable) msvg_legend(&p, msvg_mark(MSVG_MARK_CIRCLE, "#555", 2.8), "unstable load step");
    msvg_legend(&p, msvg_dashed("#2a8a2a", 1.2), "hand-derived snap force f(l1) H");
    msvg_plot_end(&p);
    return msvg_close(&g);
}

/* the planar development (or, cylinder != 0, the wrapped tube) at the
 * records sel[0..n), one panel each, all at one scale */
static int write_states(const char *path, const mft_model *M, const mft_history *h, const int *sel, const char *const *tags,
                        int n, int cylinder)
{
    msvg g;
    msvg_plot p;
    double r[4] = {HUGE_VAL, -HUGE_VAL, HUGE_VAL, -HUGE_VAL}, sc = 24.0, pw, ph, yaw = -12.0, pitch = 28.0;
    int k, ok = 1;
    char lab[MAXBITS / 4 + 2];
    for (k = 0; k < n; ++k) {
        if (cylinder) ok = ok && msvg_mft_cylinder_extent(M, h->rec[sel[k]].x, yaw, pitch, r);
        else msvg_mft_extent(M, h->rec[sel[k]].x, 0.6, r);
    }
    if (!ok) return 0;
    msvg_nice_range(&r[0], &r[1], 16);
    msvg_nice_range(&r[2], &r[3], 8);
    pw = (r[1] - r[0]) * sc; ph = (r[3] - r[2]) * sc;
    if (!msvg_open(&g, path, pw + 110, 80 + n * (ph + 70) + 40)) return 0;
    if (cylinder)
        msvg_title(&g, "The development wrapped on the tube (s &#8594; angle s/R), orthographic view",
                   M->H < 1.5 * MSVG_PI * M->R
                       ? "H = &#960;R: half the circumference is modelled (the other half is not drawn); "
                         "axes: picture plane, yaw -12&#176;, pitch 28&#176;"
                       : "H = 2&#960;R, the whole circumference; its seam s = 0 &#8801; H is not tied, so it parts under load; "
                         "yaw -12&#176;, pitch 28&#176;");
    else
        msvg_title(&g, "Planar development under the axial end force (Table S1 MFT)",
                   "base clamped at z = 0; the strips between the rigid elements are the folds");
    for (k = 0; k < n && ok; ++k) {
        const mft_record *rec = &h->rec[sel[k]];
        int bits[MAXBITS], nb = mft_fold_states(M, rec->x, bits);
        mft_state_label(bits, nb, lab);
        msvg_plot_begin_equal(&p, &g, 80, 80 + k * (ph + 70), sc, r[0], r[1], r[2], r[3],
                              k == n - 1 ? (cylinder ? "picture plane u [mm] (tube axis to the right)" : "z [mm] (axial)") : "",
                              cylinder ? "v [mm]" : "s [mm]", "");
        msvg_text(&g, 80, 72 + k * (ph + 70), 12, "start", "black",
                  "F = %.3f N %s: u_z = %.3f mm, u_s = %.3f mm, state %s, %d of %d circular folds open", rec->load.Fz,
                  tags[k], msvg_clean(rec->end.uz, 5e-4), msvg_clean(rec->end.us, 5e-4), lab, msvg_mft_open_circular(M, rec->x), M->N - 1);
        if (cylinder) ok = msvg_mft_cylinder(&p, M, rec->x, yaw, pitch);
        else msvg_mft_planar(&p, M, rec->x);
        if (k == n - 1) { msvg_mft_legend(&p); p.legend_at = MSVG_LEGEND_BELOW; }
        msvg_plot_end(&p);
    }
    return msvg_close(&g) && ok;
}

static int usage(FILE *f, int rc)
{
    fprintf(f, "usage: ramp [--steps N] [--force F] [--out DIR] [--quiet] [--help]\n"
               "  quasi-static axial force ramp 0 -> F on the Table S1 semi-bistable MFT\n"
               "  --steps N   load steps after the reference state (default 32, 1..4000)\n"
               "  --force F   terminal axial end force in N (default 1.6, the S9 value,\n"
               "              or 1.4 x the hand-derived snap force if that is higher)\n"
               "  --out DIR   output directory, created if missing (default out)\n"
               "  --quiet     no progress line on stderr\n");
    return rc;
}

int main(int argc, char **argv)
{
    mft_config cfg = mft_config_default();
    mft_model M;
    mft_history h;
    mft_qs_opts o;
    ex_progress prog;
    char msg[256], path[1024], lab[MAXBITS / 4 + 2];
    const char *out = "out", *tags[4];
    double Fend = 0.0, F_hand, fl1, gam_hand, gam_mean = 0.0;
    int steps = 32, quiet = 0, i, j, st, snap = -1, snap_end = -1, rc = 0, sel[4], nsel = 0, bits[MAXBITS];

    for (i = 1; i < argc; ++i) {
        char *end = NULL;
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) return usage(stdout, 0);
        if (!strcmp(argv[i], "--quiet")) { quiet = 1; continue; }
        if (i + 1 >= argc || (strcmp(argv[i], "--steps") && strcmp(argv[i], "--force") && strcmp(argv[i], "--out"))) {
            fprintf(stderr, "ramp: unknown option or missing value: '%s'\n", argv[i]);
            return usage(stderr, 2);
        }
        if (!strcmp(argv[i], "--steps")) {
            long v = strtol(argv[++i], &end, 10);
            if (*end || v < 1 || v > 4000) { fprintf(stderr, "ramp: --steps must be in 1..4000, got '%s'\n", argv[i]); return 2; }
            steps = (int)v;
        } else if (!strcmp(argv[i], "--force")) {
            Fend = strtod(argv[++i], &end);
            if (*end || !(Fend > 0.0 && Fend < 1e3)) { fprintf(stderr, "ramp: --force must be in (0, 1000) N, got '%s'\n", argv[i]); return 2; }
        } else out = argv[++i];
    }

    /* 1. the model */
    st = mft_model_init(&M, &cfg, msg, sizeof msg);
    if (st != MFT_OK) { fprintf(stderr, "ramp: model: %s (%s)\n", mft_result_string(st), msg); return 1; }
    if (!ex_mkdir_p(out)) return 1;
    printf("mft.h %s - Table S1 semi-bistable MFT: N = %d, R = %g mm, l = %g mm, beta = %g deg, H = %g pi R = %.4f mm\n",
           mft_version(), M.N, M.R, M.l, M.beta * 180.0 / MSVG_PI, M.H / (MSVG_PI * M.R), M.H);
    printf("  circular fold law k = [%g, %g, %g] N/mm^2, breakpoints [%g, %g] mm; helical k = %g N/mm^2\n", M.circ[0].k[0],
           M.circ[0].k[1], M.circ[0].k[2], M.circ[0].brk[0], M.circ[0].brk[1], M.helic[0].k[0]);

    /* by hand: under an axial end force every connector strip carries a
     * uniform opening gamma with F = f(gamma) H (SPC: one pair of length H,
     * TPC: pairs of length H1 + H2 = H). The closed branch ends at the first
     * breakpoint l1, so the snap force is f(l1) H */
    fl1 = mft_law_force(&M.circ[0], M.circ[0].brk[0]);
    F_hand = fl1 * M.H;
    if (Fend == 0.0) Fend = 1.4 * F_hand > 1.6 ? ceil(14.0 * F_hand) / 10.0 : 1.6;
    printf("  ramp: F = 0 -> %g N in %d steps\n", Fend, steps);

    /* 2. the ramp: force control, stability of every step */
    st = mft_history_alloc(&h, &M, MFT_CONTROL_FORCE, steps + 1);
    if (st != MFT_OK) { fprintf(stderr, "ramp: history: %s\n", mft_result_string(st)); return 1; }
    memset(&o, 0, sizeof o);
    o.nsteps = steps;
    o.load_end.control = MFT_CONTROL_FORCE;
    o.load_end.Fz = Fend;
    o.newton = mft_newton_opts_default();
    o.stability = 1;
    ex_progress_begin(&prog, "ramp", steps, quiet);
    o.progress = ex_progress_cb;
    o.user = &prog;
    st = mft_quasistatic(&M, &o, &h, NULL);
    ex_progress_end(&prog);
    if (st != MFT_OK)
        fprintf(stderr, "ramp: step %d did not converge (%s); the %d converged records are kept\n", h.failed_step,
                mft_result_string(st), h.count);
    if (h.count < 1) { mft_history_free(&h); return 1; }

    /* 3. the snap: the first run of steps in which circular folds open */
    for (i = 1; i < h.count && snap < 0; ++i)
        if (msvg_mft_open_circular(&M, h.rec[i].x) > msvg_mft_open_circular(&M, h.rec[i - 1].x)) snap = i;
    if (snap > 0)
        for (snap_end = snap; snap_end + 1 < h.count; ++snap_end)
            if (msvg_mft_open_circular(&M, h.rec[snap_end + 1].x) <= msvg_mft_open_circular(&M, h.rec[snap_end].x)) break;

    printf("\n step   F [N]   uz [mm]   us [mm]  slope [rad]  state  open circ  stable  iter\n");
    for (i = 0; i < h.count; ++i) {
        const mft_record *r = &h.rec[i];
        int nb = mft_fold_states(&M, r->x, bits);
        if (h.count > 41 && i % ((h.count + 39) / 40) && i != h.count - 1 && !(snap > 0 && i >= snap - 1 && i <= snap_end))
            continue;
        mft_state_label(bits, nb, lab);
        printf("%5d %7.4f %9.4f %9.4f %11.5f  %5s  %5d/%d  %6s  %4d%s\n", i, r->load.Fz, r->end.uz, r->end.us, r->end.theta,
               lab, msvg_mft_open_circular(&M, r->x), M.N - 1, r->stable < 0 ? "?" : r->stable ? "yes" : "NO",
               r->iterations, i == snap ? "  <- snap" : "");
    }

    /* 4. against the hand values: the snap force above, and on the open
     * branch gamma = l2 + (F/H - f(l2)) / k3 */
    gam_hand = M.circ[0].brk[1] + (Fend / M.H - M.circ[0].fb[1]) / M.circ[0].k[2];
    for (j = 0; j + 1 < M.N; ++j) gam_mean += h.rec[h.count - 1].x[3 * M.N + j] / (M.N - 1);
    printf("\nsummary\n");
    if (snap > 0)
        printf("  snap: circular folds open between step %d (F = %.4f N) and step %d (F = %.4f N); uz jumps %.4f -> %.4f mm\n",
               snap - 1, h.rec[snap - 1].load.Fz, snap, h.rec[snap].load.Fz, h.rec[snap - 1].end.uz, h.rec[snap_end].end.uz);
    else
        printf("  snap: none up to F = %.4f N\n", h.rec[h.count - 1].load.Fz);
    printf("  hand-derived snap force f(l1) H = %.3g N/mm * %.4f mm = %.4f N (%s)\n", fl1, M.H, F_hand,
           snap > 0 && F_hand > h.rec[snap - 1].load.Fz && F_hand <= h.rec[snap].load.Fz ? "inside the bracket" : "not bracketed");
    if (h.status == MFT_OK && snap > 0)
        printf("  open-branch gamma at F = %g N: model mean %.4f mm, hand l2 + (F/H - f(l2))/k3 = %.4f mm\n", Fend, gam_mean,
               gam_hand);

    /* 5. outputs: the CSV and three pictures */
    snprintf(path, sizeof path, "%s/ramp.csv", out);
    if (mft_history_write_csv(path, &M, &h) != MFT_OK) { fprintf(stderr, "ramp: cannot write '%s'\n", path); rc = 1; }
    else printf("wrote %s\n", path);
    snprintf(path, sizeof path, "%s/ramp_curve.svg", out);
    if (!write_curve(path, &M, &h, snap, F_hand)) { fprintf(stderr, "ramp: cannot write '%s'\n", path); rc = 1; }
    else printf("wrote %s\n", path);
    sel[nsel] = 0; tags[nsel++] = "(reference)";
    if (snap > 1) { sel[nsel] = snap - 1; tags[nsel++] = "(last step before the snap)"; }
    if (snap > 0) { sel[nsel] = snap_end; tags[nsel++] = "(first step after the snap)"; }
    if (h.count - 1 > (snap > 0 ? snap_end : 0)) { sel[nsel] = h.count - 1; tags[nsel++] = "(end of the ramp)"; }
    snprintf(path, sizeof path, "%s/ramp_planar.svg", out);
    if (!write_states(path, &M, &h, sel, tags, nsel, 0)) { fprintf(stderr, "ramp: cannot write '%s'\n", path); rc = 1; }
    else printf("wrote %s\n", path);
    if (nsel == 4) { sel[2] = sel[3]; tags[2] = tags[3]; nsel = 3; } /* cylinder: reference, before, end */
    snprintf(path, sizeof path, "%s/ramp_cylinder.svg", out);
    if (!write_states(path, &M, &h, sel, tags, nsel, 1)) { fprintf(stderr, "ramp: cannot write '%s'\n", path); rc = 1; }
    else printf("wrote %s\n", path);

    if (h.status != MFT_OK) rc = 1;
    mft_history_free(&h);
    return rc;
}
