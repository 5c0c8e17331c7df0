/* path.c - the Table S1 MFT's force-displacement path through its snaps.
 *
 * 1. Pseudo-arclength continuation in the end force Fz (mft_continue) from
 *    the unloaded reference, -0.5 N <= Fz <= 3 N: stable and unstable
 *    parts, limit points (the load turns), branch points, contact changes.
 * 2. The same equilibria traced under a prescribed end displacement
 *    (0 <= uz <= 8 mm): stability under displacement control, branch points.
 * 3. The force-controlled ramp (mft_quasistatic) up to 3 N and back down
 *    to -0.5 N, and the snaps it makes, reported as what they are: the limit
 *    point where the loading branch ends, the state it jumps to
 *    (mft_cont_jump: relaxed under the limit load), and the return limit
 *    point of the branch jumped to (continued down from the target), which
 *    closes the hysteresis loop.
 *
 *   cc -O2 -I.. path.c -lm && ./a.out [outdir] [--quiet]  (default out/; progress
 *                                                      on stderr unless --quiet)
 *   ./a.out --compress                                 -10 mm compression runs
 * Writes path.csv, path_disp.csv, path_ramp.csv, path.svg. */
#if !defined(_WIN32) && !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L /* isatty: a progress line rewritten in place on a terminal */
#endif
#define MFT_IMPLEMENTATION
#include "../mft.h"
#include "mft_svg.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static const char *kind_name(int k)
{
    static const char *n[] = {"regular", "start", "fold", "branch", "contact", "end"};
    return k >= 0 && k <= 5 ? n[k] : "?";
}

static void write_path_csv(const char *file, const mft_path *p, const char *param)
{
    FILE *f = fopen(file, "w");
    int i;
    if (!f) return;
    fprintf(f, "point,%s,s,kind,stable,nneg,end_uz,reaction,label\n", param);
    for (i = 0; i < p->count; ++i) {
        const mft_path_point *q = &p->pt[i];
        fprintf(f, "%d,%.10g,%.8g,%s,%d,%d,%.10g,%.10g,%s\n", i, q->lambda, q->s, kind_name(q->kind), q->stable, q->nneg,
                q->end_uz, q->reaction, q->label);
    }
    fclose(f);
}

/* top of the force range [N]: above the hand-derived snap force f(l1) H =
 * 0.18 N/mm * 2 pi R = 2.26 N of the Table S1 tube */
#define FTOP 3.0

#define COL_STABLE "#1f5fbf"
#define COL_UNSTABLE "#d03020"
#define COL_UP "#f08a00"
#define COL_DOWN "#8a2be2"

/* a force ramp's records (dots) and its jumps (dotted: end uz moving more
 * than 0.3 mm in one record) */
static void draw_ramp(msvg_plot *P, const mft_history *h, const char *col)
{
    int i;
    msvg_curve_stride(P, &h->rec[0].end.uz, sizeof(mft_record), &h->rec[0].load.Fz, sizeof(mft_record), h->count,
                      msvg_mark(MSVG_MARK_DOT, col, 1.3));
    for (i = 1; i < h->count; ++i)
        if (fabs(h->rec[i].end.uz - h->rec[i - 1].end.uz) > 0.3)
            msvg_segment(P, h->rec[i - 1].end.uz, h->rec[i - 1].load.Fz, h->rec[i].end.uz, h->rec[i].load.Fz,
                         msvg_dotted(col, 1.5), 0);
}

static void draw_picture(const char *file, const mft_path *pf, const mft_path *ret, double (*jumps)[4], int njump,
                         const mft_path *pd, const mft_path *br, int nbr, const mft_history *up, const mft_history *down)
{
    msvg g;
    msvg_plot A, B;
    msvg_style st = msvg_solid(COL_STABLE, 2.0), un = msvg_dashed(COL_UNSTABLE, 1.5);
    int i;
    if (!msvg_open(&g, file, 1240, 560)) { fprintf(stderr, "path: cannot write %s\n", file); return; }
    msvg_title(&g, "Table S1 MFT (N = 6): equilibrium paths by pseudo-arclength continuation",
               "left: continuation in the end force and the force-controlled ramp; right: prescribed end displacement");
    msvg_plot_begin(&A, &g, 80, 70, 500, 400, -0.5, 9.5, -0.8, 4.6, "end displacement u_z [mm]", "axial end force F_z [N]",
                    "stability under force control");
    msvg_zero_lines(&A);
    draw_ramp(&A, up, COL_UP);
    draw_ramp(&A, down, COL_DOWN);
    msvg_mft_path(&A, pf, 0, st, un, st, NULL, NULL, 1);
    msvg_mft_path(&A, ret, 0, st, un, st, NULL, NULL, 1);
    for (i = 0; i < njump; ++i)
        msvg_segment(&A, jumps[i][0], jumps[i][1], jumps[i][2], jumps[i][3], msvg_solid("#222", 1.2), 1);
    msvg_legend(&A, st, "stable");
    msvg_legend(&A, un, "unstable");
    msvg_mft_path_legend(&A, 1);
    msvg_legend(&A, msvg_solid("#222", 1.2), "snap: limit point to jump target (mft_cont_jump)");
    msvg_legend(&A, msvg_mark(MSVG_MARK_DOT, COL_UP, 2.5), "force ramp up, 0.02 N steps (jumps dotted)");
    msvg_legend(&A, msvg_mark(MSVG_MARK_DOT, COL_DOWN, 2.5), "force ramp down from 3 N");
    msvg_plot_end(&A);
    msvg_plot_begin(&B, &g, 700, 70, 500, 400, -0.5, 9.5, -0.8, 4.6, "prescribed end displacement u_z [mm]",
                    "axial reaction force [N]", "stability under displacement control");
    msvg_zero_lines(&B);
    for (i = 0; i < nbr; ++i) msvg_mft_path(&B, &br[i], 0, st, un, st, NULL, NULL, 1);
    msvg_mft_path(&B, pd, 0, st, un, st, NULL, NULL, 1);
    msvg_legend(&B, st, "stable");
    msvg_legend(&B, un, "unstable");
    msvg_mft_path_legend(&B, 1);
    msvg_plot_end(&B);
    if (!msvg_close(&g)) fprintf(stderr, "path: error writing %s\n", file);
}

/* ---- the -10 mm compression runs (step control) ------------------------ */
static int compress_runs(void)
{
    static const double Cs[6] = {1.3 / 0.9, 0.5, 1.0, 2.0, 4.0, 1.3 / 0.9};
    static const int Ns[6] = {6, 6, 6, 6, 6, 4}, steps[4] = {10, 20, 40, 80};
    int v, k, ok = 0, okadm = 0, first = 0, total = 0, cut;
    for (cut = 1; cut >= 0; --cut) {
        ok = okadm = first = total = 0;
        for (v = 0; v < 6; ++v)
            for (k = 0; k < 4; ++k) {
                mft_config cfg = mft_config_default();
                mft_model M;
                char msg[200];
                mft_qs_opts o;
                mft_history h;
                int st, i;
                double pm = 0.0;
                cfg.n_modules = Ns[v];
                mft_law_linear(&cfg.helic_default, 0.9 * Cs[v]);
                if (mft_model_init(&M, &cfg, msg, sizeof msg) != MFT_OK) { fprintf(stderr, "%s\n", msg); return 1; }
                memset(&o, 0, sizeof o);
                o.nsteps = steps[k];
                o.no_cut = !cut;
                o.load_start.control = o.load_end.control = MFT_CONTROL_DISP;
                o.load_end.uz = -10.0;
                if (mft_history_alloc(&h, &M, MFT_CONTROL_DISP, o.nsteps + 1) != MFT_OK) return 1;
                st = mft_quasistatic(&M, &o, &h, NULL);
                ++total;
                for (i = 0; i < M.N; ++i) {
                    const double *x = h.rec[h.count - 1].x;
                    if (fabs(x[3 * i + 1]) > pm) pm = fabs(x[3 * i + 1]);
                    if (fabs(x[3 * i + 2]) > pm) pm = fabs(x[3 * i + 2]);
                }
                if (st == MFT_OK) { ++ok; if (pm <= 1.0) ++okadm; }
                else if (h.failed_step == 1) ++first;
                printf("  %s N=%d C=%.3f nsteps=%2d: %-6s records %2d, end uz %8.4f mm, reaction %9.4g N, max |phi| %8.3f rad\n",
                       cut ? "cut" : "no-cut", Ns[v], Cs[v], steps[k], st == MFT_OK ? "ok" : "FAILED", h.count,
                       h.rec[h.count - 1].end.uz, h.rec[h.count - 1].end.reaction, pm);
                mft_history_free(&h);
            }
        printf("%s: %d of %d runs reach -10 mm (%d with every |phi| <= 1 rad); %d fail at the first step\n",
               cut ? "with step cutting" : "without step cutting", ok, total, okadm, first);
    }
    /* the Table S1 tube's compression path by continuation in uz */
    {
        mft_config cfg = mft_config_default();
        mft_model M;
        mft_cont_param par;
        mft_cont_opts o = mft_cont_opts_default();
        mft_path p;
        double x[MFT_STATE_MAX_X + 1], umin = 0.0, Rmin = 0.0;
        char msg[200];
        int i;
        if (mft_model_init(&M, &cfg, msg, sizeof msg) != MFT_OK) return 1;
        memset(&par, 0, sizeof par);
        par.kind = MFT_PARAM_UZ;
        o.direction = -1; o.lambda_min = -10.0; o.lambda_max = 8.0; o.max_steps = 200;
        if (mft_path_alloc(&p, mft_model_nx(&M, MFT_CONTROL_DISP), 400, M.alloc_ctx) != MFT_OK ||
            mft_reference(&M, MFT_CONTROL_DISP, x, NULL) != MFT_OK) return 1;
        mft_continue(&M, &par, 0.0, x, &o, &p);
        for (i = 0; i < p.count && p.pt[i].lambda <= 1e-9; ++i)
            if (p.pt[i].lambda < umin) { umin = p.pt[i].lambda; Rmin = p.pt[i].reaction; }
        printf("continuation from uz = 0 toward -10 mm (Table S1 tube): the most compressed point traced is uz = %.3g mm, "
               "reaction %.4g N (%d points before uz turns positive again)\n", umin, Rmin, i);
        mft_path_free(&p);
    }
    return 0;
}

int main(int argc, char **argv)
{
    const char *dir = "out";
    char path[512], msg[200];
    mft_config cfg = mft_config_default();
    mft_model M;
    mft_cont_param par, pard;
    mft_cont_opts o = mft_cont_opts_default();
    mft_path pf, pd, ret;
    mft_qs_opts qo;
    mft_history up, down;
    double x[MFT_STATE_MAX_X + 1], xt[MFT_STATE_MAX_X + 1], lt;
    int nx, nxd, i, nsnap = 0, nbr = 0;
    double jumps[2][4]; /* limit point (uz, F) -> jump target (uz, F) */
    mft_path br[2];
    clock_t t0;
    FILE *f;
    ex_progress pr;
    if ((i = ex_check_args(argc, argv,
                           "usage: path [DIR] [--quiet]   the force and displacement paths, the ramp's snaps\n"
                           "              (writes DIR/path.csv, path_disp.csv, path_ramp.csv, path.svg; default DIR out)\n"
                           "       path --compress          the -10 mm compression runs\n",
                           "--quiet --compress")) >= 0)
        return i;
    if (ex_has_flag(argc, argv, "--compress")) return compress_runs();
    for (i = 1; i < argc; ++i) if (argv[i][0] != '-') dir = argv[i];
    ex_progress_begin(&pr, "path", 4, ex_has_flag(argc, argv, "--quiet"));
    if (!ex_mkdir_p(dir)) return 1;
    if (mft_model_init(&M, &cfg, msg, sizeof msg) != MFT_OK) { fprintf(stderr, "%s\n", msg); return 1; }
    nx = mft_model_nx(&M, MFT_CONTROL_FORCE);
    nxd = mft_model_nx(&M, MFT_CONTROL_DISP);

    /* 1. continuation in Fz */
    memset(&par, 0, sizeof par);
    par.kind = MFT_PARAM_FZ;
    o.ds = 0.02; o.lambda_min = -0.5; o.lambda_max = FTOP; o.max_steps = 3000;
    if (mft_path_alloc(&pf, nx, 4000, M.alloc_ctx) != MFT_OK || mft_reference(&M, MFT_CONTROL_FORCE, x, NULL) != MFT_OK) return 1;
    t0 = clock();
    mft_continue(&M, &par, 0.0, x, &o, &pf);
    printf("force continuation: %d points, %d limit points, %d branch points, %d contact changes, %d factorizations, "
           "%.2f s (%s)\n", pf.count, pf.nfold, pf.nbranch, pf.ncontact, pf.nsolves, (double)(clock() - t0) / CLOCKS_PER_SEC,
           pf.status == MFT_OK ? "reached the bound" : mft_result_string(pf.status));
    for (i = 0; i < pf.count; ++i)
        if (pf.pt[i].kind == MFT_PT_FOLD || pf.pt[i].kind == MFT_PT_BRANCH)
            printf("  %-6s Fz = %9.6f N  uz = %7.4f mm  state %s  negative eigenvalues after: %d\n", kind_name(pf.pt[i].kind),
                   pf.pt[i].lambda, pf.pt[i].end_uz, pf.pt[i].label, pf.pt[i].nneg);
    snprintf(path, sizeof path, "%s/path.csv", dir);
    write_path_csv(path, &pf, "Fz");

    ex_progress_step(&pr, 1);
    /* 2. the same equilibria under displacement control */
    memset(&pard, 0, sizeof pard);
    pard.kind = MFT_PARAM_UZ;
    o.lambda_min = 0.0; o.lambda_max = 8.0;
    if (mft_path_alloc(&pd, nxd, 4000, M.alloc_ctx) != MFT_OK || mft_reference(&M, MFT_CONTROL_DISP, x, NULL) != MFT_OK) return 1;
    t0 = clock();
    {
        /* from the reference's own end displacement (the contact smoothing's
         * ~1.6e-4 mm), where x is an equilibrium: under the face gaps the
         * closed tube's contacts tie at every face end and the correction to
         * uz = 0 takes more than the corrector's iterations */
        mft_end e0;
        mft_end_outputs(&M, x, &e0);
        mft_continue(&M, &pard, e0.uz, x, &o, &pd);
    }
    printf("displacement continuation: %d points, %d limit points, %d branch points, %d contact changes, %.2f s (%s)\n",
           pd.count, pd.nfold, pd.nbranch, pd.ncontact, (double)(clock() - t0) / CLOCKS_PER_SEC,
           pd.status == MFT_OK ? "reached the bound" : mft_result_string(pd.status));
    for (i = 0; i < pd.count; ++i)
        if (pd.pt[i].kind == MFT_PT_FOLD || pd.pt[i].kind == MFT_PT_BRANCH)
            printf("  %-6s uz = %7.4f mm  F = %9.6f N  state %s  negative eigenvalues after: %d\n", kind_name(pd.pt[i].kind),
                   pd.pt[i].lambda, pd.pt[i].reaction, pd.pt[i].label, pd.pt[i].nneg);
    snprintf(path, sizeof path, "%s/path_disp.csv", dir);
    write_path_csv(path, &pd, "uz");
    /* branch switching at the first branch point: the branches that leave
     * the symmetric one there, in both senses of the critical mode */
    nbr = 0;
    for (i = 0; i < pd.count && nbr == 0; ++i)
        if (pd.pt[i].kind == MFT_PT_BRANCH) {
            int sg;
            for (sg = -1; sg <= 1; sg += 2) {
                mft_path *b = &br[nbr];
                if (mft_path_alloc(b, nxd, 4000, M.alloc_ctx) != MFT_OK) return 1;
                o.max_steps = 400;
                mft_continue_branch(&M, &pard, &pd, i, sg, &o, b);
                o.max_steps = 3000;
                printf("  switched at uz = %.4f mm (sense %+d): %d points, %d limit, %d branch points, end uz %.4f mm, F %.4f N, "
                       "state %s, stable %d (%s)\n", pd.pt[i].lambda, sg, b->count, b->nfold, b->nbranch,
                       b->pt[b->count - 1].lambda, b->pt[b->count - 1].reaction, b->pt[b->count - 1].label,
                       b->pt[b->count - 1].stable, b->status == MFT_OK ? "ok" : mft_result_string(b->status));
                ++nbr;
            }
        }

    ex_progress_step(&pr, 2);
    /* 3. the force ramp up and down; the snaps as limit point + jump + return */
    memset(&qo, 0, sizeof qo);
    qo.nsteps = 150; qo.load_end.Fz = FTOP; qo.stability = 1;
    if (mft_history_alloc(&up, &M, MFT_CONTROL_FORCE, qo.nsteps + 1) != MFT_OK) return 1;
    mft_quasistatic(&M, &qo, &up, NULL);
    qo.nsteps = 175; qo.load_start.Fz = FTOP; qo.load_end.Fz = -0.5;
    if (mft_history_alloc(&down, &M, MFT_CONTROL_FORCE, qo.nsteps + 1) != MFT_OK) return 1;
    mft_quasistatic(&M, &qo, &down, NULL);
    printf("force ramp: up %d records (%s), down %d records (%s)\n", up.count, up.status ? mft_result_string(up.status) : "ok",
           down.count, down.status ? mft_result_string(down.status) : "ok");
    for (i = 1; i < up.count; ++i)
        if (fabs(up.rec[i].end.uz - up.rec[i - 1].end.uz) > 0.3)
            printf("  ramp up jumps between %.3f and %.3f N: uz %.4f -> %.4f mm\n", up.rec[i - 1].load.Fz, up.rec[i].load.Fz,
                   up.rec[i - 1].end.uz, up.rec[i].end.uz);
    for (i = 1; i < down.count; ++i)
        if (fabs(down.rec[i].end.uz - down.rec[i - 1].end.uz) > 0.3)
            printf("  ramp down jumps between %.3f and %.3f N: uz %.4f -> %.4f mm\n", down.rec[i - 1].load.Fz,
                   down.rec[i].load.Fz, down.rec[i - 1].end.uz, down.rec[i].end.uz);
    snprintf(path, sizeof path, "%s/path_ramp.csv", dir);
    f = fopen(path, "w");
    if (f) {
        fprintf(f, "leg,record,Fz,end_uz,stable\n");
        for (i = 0; i < up.count; ++i) fprintf(f, "up,%d,%.8g,%.8g,%d\n", i, up.rec[i].load.Fz, up.rec[i].end.uz, up.rec[i].stable);
        for (i = 0; i < down.count; ++i) fprintf(f, "down,%d,%.8g,%.8g,%d\n", i, down.rec[i].load.Fz, down.rec[i].end.uz, down.rec[i].stable);
        fclose(f);
    }
    ex_progress_step(&pr, 3);
    /* the first limit point where the stable loading branch ends */
    mft_path_alloc(&ret, nx, 2000, M.alloc_ctx);
    {
        mft_end e;
        int bits[64], nb;
        double Fup = 0.0;
        char lab[20];
        for (i = 1; i < pf.count; ++i)
            if (pf.pt[i].kind == MFT_PT_FOLD && pf.pt[i - 1].stable == 1) break;
        if (i < pf.count && mft_cont_jump(&M, &par, &pf, i, 0.0, xt, &lt) == MFT_OK) {
            mft_end_outputs(&M, xt, &e);
            nb = mft_fold_states(&M, xt, bits);
            mft_state_label(bits, nb, lab);
            printf("snap (loading): limit point Fz = %.6f N at uz = %.4f mm (state %s) -> jumps to uz = %.4f mm (state %s, stable)\n",
                   pf.pt[i].lambda, pf.pt[i].end_uz, pf.pt[i].label, e.uz, lab);
            jumps[nsnap][0] = pf.pt[i].end_uz; jumps[nsnap][1] = pf.pt[i].lambda; jumps[nsnap][2] = e.uz; jumps[nsnap][3] = lt;
            ++nsnap;
            Fup = pf.pt[i].lambda;
            /* the branch jumped to, unloaded until it ends: the return limit point */
            o.lambda_min = -1.0; o.lambda_max = FTOP; o.direction = -1;
            mft_continue(&M, &par, lt, xt, &o, &ret);
            for (i = 1; i < ret.count; ++i)
                if (ret.pt[i].kind == MFT_PT_FOLD && ret.pt[i - 1].stable == 1) break;
            if (i < ret.count && mft_cont_jump(&M, &par, &ret, i, 0.0, xt, &lt) == MFT_OK) {
                mft_end_outputs(&M, xt, &e);
                nb = mft_fold_states(&M, xt, bits);
                mft_state_label(bits, nb, lab);
                printf("snap (unloading): limit point Fz = %.6f N at uz = %.4f mm (state %s) -> jumps to uz = %.4f mm (state %s, stable)\n",
                       ret.pt[i].lambda, ret.pt[i].end_uz, ret.pt[i].label, e.uz, lab);
                jumps[nsnap][0] = ret.pt[i].end_uz; jumps[nsnap][1] = ret.pt[i].lambda; jumps[nsnap][2] = e.uz; jumps[nsnap][3] = lt;
                printf("hysteresis loop: loading snaps at %.6f N, unloading snaps back at %.6f N\n", Fup, ret.pt[i].lambda);
                ++nsnap;
            }
        }
    }

    ex_progress_step(&pr, 4);
    ex_progress_end(&pr);
    /* picture */
    snprintf(path, sizeof path, "%s/path.svg", dir);
    draw_picture(path, &pf, &ret, jumps, nsnap, &pd, br, nbr, &up, &down);
    printf("wrote %s/path.csv, path_disp.csv, path_ramp.csv, path.svg (%d snaps reported)\n", dir, nsnap);
    mft_path_free(&pf); mft_path_free(&pd); mft_path_free(&ret);
    for (i = 0; i < nbr; ++i) mft_path_free(&br[i]);
    mft_history_free(&up); mft_history_free(&down);
    return 0;
}
