/* draw_module.c - the module and the two connectors as mft.h builds them.
 *
 *   cc -std=c99 -O2 -I. examples/draw_module.c -o build/draw_module -lm
 *   build/draw_module [DIR]          (DIR defaults to out/, created if missing)
 *
 * writes DIR/module.svg      the planar development of one module at q = 0:
 *                            nodes A..G, elements, pivots, the helical crease,
 *                            n_c and n_sp, the end point; standard and mirrored
 *                            module at the default H = 2 pi R, H = pi R, and a
 *                            zoom on the short face H1 of the default module
 *        DIR/connectors.svg  SPC and TPC between two modules at a prescribed
 *                            end displacement, with the library's pair
 *                            elongations (the face gaps, the default) beside
 *                            the gap between the reconstructed nodes and
 *                            Eq. 15 as written (MFT_CONFORM_EQ15) read on the
 *                            same state
 *        DIR/reconstruction.svg  one stable state of the four-module tube
 *                            (chosen helical law) under Eq. 15 as written and
 *                            under the face gaps (the default), with the gap
 *                            at the TPC's node G
 *                            (two sweeps, ~1 s: a progress line on stderr)
 * Every coordinate comes from mft_model_init, mft_global_nodes,
 * mft_module_elongations, mft_connector_elongations, mft_newton and mft_sweep.
 */
#if !defined(_WIN32) && !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L
#endif
#define MFT_IMPLEMENTATION
#include "mft.h"
#include "mft_svg.h"

#define COL_CREASE "#7b2d8b"
#define COL_NC "#1a7f37"
#define COL_NSP "#c2410c"
#define NODE(X, m, k) msvg_mft_node((X), (m), MFT_NODE_##k)

static int model_form(mft_model *M, int n, double H_factor, int hand, int con, int form)
{
    mft_config c = mft_config_default();
    char msg[200];
    int st;
    c.connector_form = form;
    c.n_modules = n;
    c.H_factor = H_factor;
    c.hand[0] = hand;
    if (n > 1) c.connector[0] = con;
    st = mft_model_init(M, &c, msg, sizeof msg);
    if (st != MFT_OK) fprintf(stderr, "draw_module: %s (%s)\n", mft_result_string(st), msg);
    return st == MFT_OK;
}
static int model(mft_model *M, int n, double H_factor, int hand, int con)
{
    return model_form(M, n, H_factor, hand, con, MFT_CONFORM_DEFAULT);
}

/* elements (filled, or dashed outlines when ref), creases and pivots of the
 * modules of X */
static void draw_modules(msvg_plot *p, const mft_model *M, const double *X, int ref)
{
    double xy[16];
    int m, n;
    msvg_style e1 = msvg_area(MSVG_COL_EL1, "#4a5a70", 0.9), e2 = msvg_area(MSVG_COL_EL2, "#7a6030", 0.9);
    if (ref) { e1 = e2 = msvg_dashed("#888", 0.8); }
    for (m = 0; m < M->N; ++m) {
        n = msvg_mft_part(X, m, 0, xy); msvg_poly(p, xy, n, 1, e1);
        n = msvg_mft_part(X, m, 1, xy); msvg_poly(p, xy, n, 1, e2);
        if (ref) continue;
        n = msvg_mft_part(X, m, 2, xy); msvg_poly(p, xy, n, 1, msvg_area(COL_CREASE, COL_CREASE, 0.3));
        msvg_segment(p, NODE(X, m, D)[0], NODE(X, m, D)[1], NODE(X, m, C)[0], NODE(X, m, C)[1], msvg_solid(COL_CREASE, 2.6), 0);
        msvg_point(p, NODE(X, m, A)[0], NODE(X, m, A)[1], msvg_mark(MSVG_MARK_CIRCLE, "black", 5.0));
        msvg_point(p, NODE(X, m, G)[0], NODE(X, m, G)[1], msvg_mark(MSVG_MARK_CIRCLE, "black", 5.0));
    }
}

/* one module at q = 0, annotated */
static void module_panel(msvg *g, const mft_model *M, double px, double py, double sc, const char *title, int zoom)
{
    msvg_plot p;
    double q[4 * MFT_MAX_MODULES] = {0}, X[MFT_NODES * 2], lo = M->sig[0] > 0 ? -1.0 : -M->H - 1.0, P[2], t = 0.35, mid[2];
    double nc[2], ns[2];
    static const char *names[MFT_NODES] = {"A", "B", "C", "D", "E", "F", "G"};
    int k, sg = M->sig[0];
    mft_global_nodes(M, q, X);
    if (zoom) msvg_plot_begin_equal(&p, g, px, py, sc, -0.1, 0.25, -0.04, 0.12, "z [mm]", "s [mm]", title);
    else msvg_plot_begin_equal(&p, g, px, py, sc, -2.5, M->l + 5.0, lo, lo + M->H + 2.0, "z [mm]", "s [mm]", title);
    msvg_clip_begin(&p);
    draw_modules(&p, M, X, 0);
    msvg_clip_end(&p);
    for (k = 0; k < MFT_NODES; ++k) {
        const double *v = msvg_mft_node(X, 0, k);
        if (k == MFT_NODE_E || k == MFT_NODE_F) continue; /* E = D and F = C in the reference */
        if (!zoom && k == MFT_NODE_D && M->H1 < 0.5) continue;  /* D sits on A: see the zoom */
        msvg_point(&p, v[0], v[1], msvg_mark(MSVG_MARK_DOT, "black", 3.0));
        msvg_label(&p, v[0], v[1], v[0] > 0.5 * M->l ? 7 : -7, (v[1] - X[1]) * sg > 0.5 * M->H ? -6 : 14, 12,
                   v[0] > 0.5 * M->l ? "start" : "end", "black", "%s%s", names[k],
                   k == MFT_NODE_C ? " = F" : k == MFT_NODE_D ? " = E" : "");
    }
    if (!zoom) {
        /* n_c and n_sp on the crease (standard frame, reflected for a mirrored module) */
        mid[0] = NODE(X, 0, D)[0] + t * (NODE(X, 0, C)[0] - NODE(X, 0, D)[0]);
        mid[1] = NODE(X, 0, D)[1] + t * (NODE(X, 0, C)[1] - NODE(X, 0, D)[1]);
        nc[0] = M->cb; nc[1] = sg * M->sb; ns[0] = -M->sb; ns[1] = sg * M->cb;
        msvg_segment(&p, mid[0], mid[1], mid[0] + 1.3 * nc[0], mid[1] + 1.3 * nc[1], msvg_solid(COL_NC, 2.4), 1);
        msvg_segment(&p, mid[0], mid[1], mid[0] + 1.3 * ns[0], mid[1] + 1.3 * ns[1], msvg_solid(COL_NSP, 2.4), 1);
        msvg_label(&p, mid[0] + 1.3 * nc[0], mid[1] + 1.3 * nc[1], 4, 4, 13, "start", COL_NC, "n<tspan font-size=\"9\">c</tspan>");
        msvg_label(&p, mid[0] + 1.3 * ns[0], mid[1] + 1.3 * ns[1], -4, 0, 13, "end", COL_NSP, "n<tspan font-size=\"9\">sp</tspan>");
        msvg_label(&p, NODE(X, 0, D)[0], NODE(X, 0, D)[1], 26, sg > 0 ? 16 : -8, 12, "start", "#222", "&#946; = %.0f&#176;",
                   M->beta * 180.0 / MSVG_PI);
        msvg_mft_end_point(M, X, P);
        msvg_point(&p, P[0], P[1], msvg_mark(MSVG_MARK_CIRCLE, "black", 4.0));
        msvg_label(&p, P[0], P[1], 8, 4, 11, "start", "black", "P (end point)");
    }
    msvg_plot_end(&p);
    if (!zoom) {
        msvg_text(g, px, p.py + p.ph + 52, 11, "start", "#333", "H = %.3f, H1 = %.4f, H2 = l tan&#946; = %.3f mm,", M->H, M->H1, M->H2);
        msvg_text(g, px, p.py + p.ph + 66, 11, "start", "#333", "l = %.1f mm, crease a = l/cos&#946; = %.2f mm", M->l, M->a);
    }
}

static int write_module_svg(const char *path)
{
    mft_model Ms, Mm, Md;
    msvg g;
    msvg_plot leg;
    double sc = 30.0;
    if (!model(&Ms, 1, 2.0, MFT_HAND_STANDARD, 0) || !model(&Mm, 1, 2.0, MFT_HAND_MIRRORED, 0) ||
        !model(&Md, 1, 1.0, MFT_HAND_STANDARD, 0))
        return 0;
    if (!msvg_open(&g, path, 1680, 660)) return 0;
    msvg_title(&g, "The MFT module as mft.h builds it: planar development at q = 0",
               "(a), (b) at the default H = 2&#960;R (the full development); (c) H = &#960;R, a reading-study variant; (d) zoom on its face H1. "
               "Element 1 turns about A, element 2 about G; the helical BiPlan joins D-C to E-F");
    module_panel(&g, &Ms, 70, 90, sc, "(a) standard module, H = 2&#960;R", 0);
    module_panel(&g, &Mm, 480, 90, sc, "(b) mirrored module (s &#8594; &#8722;s), H = 2&#960;R", 0);
    module_panel(&g, &Md, 890, 90, sc, "(c) module at H = &#960;R", 0);
    module_panel(&g, &Md, 1300, 90, 960.0, "(d) zoom on A and D = E of (c)", 1);
    memset(&leg, 0, sizeof leg);
    leg.g = &g; leg.px = 1300; leg.py = 340; leg.pw = 330; leg.ph = 10; leg.legend_at = MSVG_LEGEND_TOP_LEFT;
    msvg_legend(&leg, msvg_area(MSVG_COL_EL1, "#4a5a70", 0.9), "element 1 (rigid)");
    msvg_legend(&leg, msvg_area(MSVG_COL_EL2, "#7a6030", 0.9), "element 2 (rigid)");
    msvg_legend(&leg, msvg_solid(COL_CREASE, 2.6), "helical crease D/E - C/F (BiPlan)");
    msvg_legend(&leg, msvg_mark(MSVG_MARK_CIRCLE, "black", 5.0), "pivots A (element 1), G (element 2)");
    msvg_legend(&leg, msvg_solid(COL_NC, 2.4), "n_c: constraint normal (Eq. 18)");
    msvg_legend(&leg, msvg_solid(COL_NSP, 2.4), "n_sp: opening direction");
    msvg_plot_end(&leg);
    return msvg_close(&g);
}

/* two modules joined by connector con, at a prescribed end displacement uz */
static int connector_panel(msvg *g, int con, double uz, double px, double py)
{
    mft_model M, Me;
    mft_load L;
    mft_solve_info inf;
    msvg_plot p;
    double x[256], q0[4 * MFT_MAX_MODULES] = {0}, X0[2 * MFT_NODES * 2], X1[2 * MFT_NODES * 2], Xe[2 * MFT_NODES * 2];
    double w[4], we[4], xy[16], ex = 3.0, gap[4], tz, ts, nrm;
    static const int at[4] = {MFT_NODE_A, MFT_NODE_D, MFT_NODE_E, MFT_NODE_G};
    int i, np, npe, st;
    if (!model(&M, 2, 2.0, MFT_HAND_STANDARD, con) || !model_form(&Me, 2, 2.0, MFT_HAND_STANDARD, con, MFT_CONFORM_EQ15)) return 0;
    if (mft_model_nx(&M, MFT_CONTROL_DISP) > 256) return 0;
    st = mft_reference(&M, MFT_CONTROL_DISP, x, &inf); /* only the start point of the solve below */
    if (st != MFT_OK && st != MFT_ERR_NOT_CONVERGED) { fprintf(stderr, "draw_module: %s\n", mft_result_string(st)); return 0; }
    memset(&L, 0, sizeof L);
    L.control = MFT_CONTROL_DISP;
    L.uz = uz;
    st = mft_newton(&M, &L, x, NULL, &inf, NULL);
    if (st != MFT_OK) { fprintf(stderr, "draw_module: %s solve: %s\n", con == MFT_CON_SPC ? "SPC" : "TPC", mft_result_string(st)); return 0; }
    printf("%s pair at uz = %.2f mm: %d iterations, |r| = %.1e, reaction %.4f N\n", con == MFT_CON_SPC ? "SPC" : "TPC", uz,
           inf.iterations, inf.res_norm, -x[mft_model_nx(&M, MFT_CONTROL_DISP) - 1]);
    mft_global_nodes(&M, q0, X0);
    mft_global_nodes(&M, x, X1);
    for (i = 0; i < 2 * MFT_NODES * 2; ++i) Xe[i] = X0[i] + ex * (X1[i] - X0[i]); /* displacements x3 */
    np = mft_connector_elongations(&M, x, 0, w);
    npe = mft_connector_elongations(&Me, x, 0, we); /* the same coordinates read by Eq. 15 as written (docs/MODEL.md §4) */
    /* gap of module 1's upstream nodes beyond module 0's face B-C (true scale) */
    tz = NODE(X1, 0, C)[0] - NODE(X1, 0, B)[0]; ts = NODE(X1, 0, C)[1] - NODE(X1, 0, B)[1]; nrm = sqrt(tz * tz + ts * ts);
    for (i = 0; i < 4; ++i)
        gap[i] = ((msvg_mft_node(X1, 1, at[i])[0] - NODE(X1, 0, B)[0]) * ts - (msvg_mft_node(X1, 1, at[i])[1] - NODE(X1, 0, B)[1]) * tz) / nrm;
    printf("%s at uz = %.2f mm: node gaps A %.4f, D %.4f, E %.4f, G %.4f mm; face gaps (default) %.4f %.4f %.4f %.4f; Eq. 15 %.4f %.4f %.4f %.4f\n",
           con == MFT_CON_SPC ? "SPC" : "TPC", uz, gap[0], gap[1], gap[2], gap[3], w[0], w[1], np > 1 ? w[2] : 0.0, np > 1 ? w[3] : 0.0,
           we[0], we[1], npe > 1 ? we[2] : 0.0, npe > 1 ? we[3] : 0.0);
    msvg_plot_begin_equal(&p, g, px, py, 26.0, -1.0, 2 * M.l + 4.0, -1.0, M.H + 1.0, "z [mm]", "s [mm]",
                          con == MFT_CON_SPC ? "SPC (frame turned with face B-C): pairs over [0, H1] and [H1, H]"
                                             : "TPC (frame not turned): pairs over [0, H1] and [H1, H]");
    msvg_clip_begin(&p);
    draw_modules(&p, &M, Xe, 0);
    i = msvg_mft_part(Xe, 0, 3, xy);
    msvg_poly(&p, xy, i, 1, msvg_area(MSVG_COL_OPEN, MSVG_COL_OPEN, 0.35));
    draw_modules(&p, &M, X0, 1);
    msvg_clip_end(&p);
    msvg_plot_end(&p);
    py = p.py + p.ph + 56;
    /* face gaps: pair 1 from A (h = 0) to D (h = H1), pair 2 from G (h = H) to E (h = H1) */
    if (np == 1) msvg_text(g, px, py, 12, "start", "#222", "library pair elongation (face gaps, default): w = %.4f &#8594; %.4f mm", w[0], w[1]);
    else msvg_text(g, px, py, 12, "start", "#222", "library pair elongations (face gaps, default): A %.4f, D %.4f, E %.4f, G %.4f mm",
                   w[0], w[1], w[3], w[2]);
    msvg_text(g, px, py + 17, 12, "start", "#555", "gap of the reconstructed nodes of module n beyond face B-C of module k:");
    msvg_text(g, px, py + 34, 12, "start", "#555", "A %.4f, D %.4f, E %.4f, G %.4f mm", gap[0], gap[1], gap[2], gap[3]);
    msvg_text(g, px, py + 51, 12, "start", "#555", "gamma = %.4f mm, u(k) = %.4f mm, u(n) = %.4f mm", x[3 * M.N], msvg_clean(x[0], 5e-5),
              msvg_clean(x[3], 5e-5));
    if (npe == 1)
        msvg_text(g, px, py + 68, 12, "start", "#1f5fbf", "Eq. 15 as written, same state: w = %.4f &#8594; %.4f mm",
                  we[0], we[1]);
    else
        msvg_text(g, px, py + 68, 12, "start", "#1f5fbf", "Eq. 15 as written, same state: 1: %.4f &#8594; %.4f, 2: %.4f &#8594; %.4f mm",
                  we[0], we[1], we[2], we[3]);
    return 1;
}

static int write_connectors_svg(const char *path)
{
    msvg g;
    msvg_plot leg;
    int ok;
    if (!msvg_open(&g, path, 1250, 660)) return 0;
    msvg_title(&g, "Circular-crease connectors between module k (upstream, left) and module n (downstream)",
               "H = 2&#960;R. Dashed: reference. Filled: equilibrium at a prescribed end displacement of 0.5 mm, "
               "displacements drawn &#215;3; the numbers below are unscaled");
    ok = connector_panel(&g, MFT_CON_SPC, 0.5, 70, 80) && connector_panel(&g, MFT_CON_TPC, 0.5, 660, 80);
    memset(&leg, 0, sizeof leg);
    leg.g = &g; leg.px = 70; leg.py = 580; leg.pw = 1000; leg.ph = 0; leg.legend_at = MSVG_LEGEND_BELOW;
    msvg_legend(&leg, msvg_area(MSVG_COL_OPEN, MSVG_COL_OPEN, 0.35), "circular fold strip");
    msvg_legend(&leg, msvg_area(COL_CREASE, COL_CREASE, 0.3), "helical BiPlan D-C-F-E");
    msvg_legend(&leg, msvg_dashed("#888", 0.8), "reference q = 0");
    msvg_legend(&leg, msvg_mark(MSVG_MARK_CIRCLE, "black", 5.0), "pivots A, G");
    msvg_plot_end(&leg);
    return msvg_close(&g) && ok;
}

/* Axial gap at node G of module j+1 behind the upstream face of module j
 * (line B-C of a standard module), in module j+1's frame (docs/MODEL.md §4). */
static double gap_at_G(const mft_model *M, const double *X, int j)
{
    const double *An = msvg_mft_node(X, j + 1, MFT_NODE_A), *Gn = msvg_mft_node(X, j + 1, MFT_NODE_G);
    const double *B = msvg_mft_node(X, j, MFT_NODE_B), *C = msvg_mft_node(X, j, MFT_NODE_C);
    double es[2], ez[2], hb, zb, hc, zc, hg, zg;
    es[0] = (Gn[0] - An[0]) / M->H; es[1] = (Gn[1] - An[1]) / M->H;
    ez[0] = es[1]; ez[1] = -es[0];
#define H_(P) (((P)[0] - B[0]) * es[0] + ((P)[1] - B[1]) * es[1])
#define Z_(P) (((P)[0] - B[0]) * ez[0] + ((P)[1] - B[1]) * ez[1])
    hb = H_(B); zb = Z_(B); hc = H_(C); zc = Z_(C); hg = H_(Gn); zg = Z_(Gn);
#undef H_
#undef Z_
    return zg - (zb + (hg - hb) * (zc - zb) / (hc - hb));
}

/* One S11 state of the four-module tube (chosen helical law, SPC-TPC-SPC,
 * standard) reconstructed under connector_form: the state whose module 1
 * (upstream of the TPC) turns most open, or the state labelled want. */
static int reconstruction_panel(msvg *g, int form, double px, double py, char *want)
{
    static mft_state st[256];
    mft_config c = mft_config_default();
    mft_model M;
    msvg_plot p;
    double kh[3] = {1.3, -1.0, 1.3}, bh[2] = {0.2, 1.3}, X[4 * MFT_NODES * 2], w[4], gG;
    int n, i, best = -1;
    char title[200];
    c.n_modules = 4;
    c.connector_form = form;
    mft_law_trilinear(&c.helic_default, kh, bh); /* chosen, not from the SI (docs/STUDIES.md §4) */
    if (mft_model_init(&M, &c, NULL, 0) != MFT_OK) return 0;
    if (mft_sweep(&M, NULL, st, 256, &n, NULL, NULL, NULL) != MFT_OK || n <= 0) return 0;
    for (i = 0; i < n; ++i) {
        if (want[0] && !strcmp(st[i].label, want)) { best = i; break; }
        if (best < 0 || st[i].x[4] < st[best].x[4]) best = i;
    }
    if (!want[0]) strcpy(want, st[best].label);
    mft_global_nodes(&M, st[best].x, X);
    gG = gap_at_G(&M, X, 1);
    mft_connector_elongations(&M, st[best].x, 1, w);
    snprintf(title, sizeof title, "%s: state %s of %d%s%s%s", form == MFT_CONFORM_FACES ? "face gaps (default)" : "Eq. 15 as written (MFT_CONFORM_EQ15)",
             st[best].label, n, strcmp(st[best].label, want) ? " (" : "", strcmp(st[best].label, want) ? want : "",
             strcmp(st[best].label, want) ? " not stable)" : "");
    printf("reconstruction, %s: state %s of %d, phi1 of module 1 = %.4f rad, gap at G of module 2 = %.3f mm, energy's TPC pair 2 starts at %.3f mm\n",
           form == MFT_CONFORM_FACES ? "face gaps" : "Eq. 15", st[best].label, n, st[best].x[4], msvg_clean(gG, 5e-4), msvg_clean(w[2], 5e-4));
    msvg_plot_begin_equal(&p, g, px, py, 24.0, -1.0, 17.0, -1.0, M.H + 1.0, "z [mm]", "s [mm]", title);
    msvg_mft_planar(&p, &M, st[best].x);
    msvg_point(&p, msvg_mft_node(X, 2, MFT_NODE_G)[0], msvg_mft_node(X, 2, MFT_NODE_G)[1], msvg_mark(MSVG_MARK_CIRCLE, "black", 6.0));
    msvg_label(&p, msvg_mft_node(X, 2, MFT_NODE_G)[0], msvg_mft_node(X, 2, MFT_NODE_G)[1], 8, -8, 11, "start", "black", "G of module 2");
    msvg_plot_end(&p);
    msvg_text(g, px, p.py + p.ph + 52, 12, "start", "#222", "TPC at interface 1, node G of module 2: gap %.3f mm (nodes),", msvg_clean(gG, 5e-4));
    msvg_text(g, px, p.py + p.ph + 69, 12, "start", "#222", "energy's pair 2 starts at %.3f mm; gamma + H tan(phi1 of module 1) = %.3f mm",
              msvg_clean(w[2], 5e-4), msvg_clean(st[best].x[3 * M.N + 1] + M.H * tan(st[best].x[4]), 5e-4));
    return 1;
}

static int write_reconstruction_svg(const char *path, int quiet)
{
    msvg g;
    msvg_plot leg;
    ex_progress prog;
    char want[20] = "";
    int ok;
    if (!msvg_open(&g, path, 1180, 560)) return 0;
    msvg_title(&g, "The reconstruction of one stable state under the two connector forms (four-module MFT, SPC-TPC-SPC, standard)",
               "helical law chosen, not from the SI; true scale. Behind a standard module Eq. 15's TPC is no rigid gap: "
               "module 2's top G lies behind module 1's face (docs/MODEL.md §4)");
    ex_progress_begin(&prog, "reconstruction (two sweeps)", 2, quiet);
    ok = reconstruction_panel(&g, MFT_CONFORM_EQ15, 70, 80, want);
    ex_progress_step(&prog, 1);
    ok = ok && reconstruction_panel(&g, MFT_CONFORM_FACES, 640, 80, want);
    ex_progress_step(&prog, 2);
    ex_progress_end(&prog);
    memset(&leg, 0, sizeof leg);
    leg.g = &g; leg.px = 70; leg.py = 500; leg.pw = 1000; leg.ph = 0; leg.legend_at = MSVG_LEGEND_BELOW;
    msvg_mft_legend(&leg);
    msvg_plot_end(&leg);
    return msvg_close(&g) && ok;
}

int main(int argc, char **argv)
{
    const char *dir = "out";
    char path[1024];
    int rc = 0, i, ndir = 0, quiet = ex_has_flag(argc, argv, "--quiet");
    static const char usage[] =
        "usage: draw_module [--quiet] [DIR]   writes DIR/module.svg, DIR/connectors.svg and DIR/reconstruction.svg (default DIR: out)\n";
    if ((rc = ex_check_args(argc, argv, usage, "--quiet")) >= 0) return rc;
    rc = 0;
    for (i = 1; i < argc; ++i) {
        if (!strcmp(argv[i], "--quiet")) continue; /* silences the progress of the two sweeps */
        if (ndir++) { fprintf(stderr, "draw_module: one DIR only ('%s' and '%s')\n%s", dir, argv[i], usage); return 2; }
        dir = argv[i];
    }
    if (!ex_mkdir_p(dir)) return 1;
    snprintf(path, sizeof path, "%s/module.svg", dir);
    if (!write_module_svg(path)) { fprintf(stderr, "draw_module: cannot write '%s'\n", path); rc = 1; }
    else printf("wrote %s\n", path);
    snprintf(path, sizeof path, "%s/connectors.svg", dir);
    if (!write_connectors_svg(path)) { fprintf(stderr, "draw_module: cannot write '%s'\n", path); rc = 1; }
    else printf("wrote %s\n", path);
    snprintf(path, sizeof path, "%s/reconstruction.svg", dir);
    if (!write_reconstruction_svg(path, quiet)) { fprintf(stderr, "draw_module: cannot write '%s'\n", path); rc = 1; }
    else printf("wrote %s\n", path);
    return rc;
}
