/* draw_module.c - the pictures of the module and of the connectors in
 * docs/figures, drawn from what mft.h computes.
 *
 *   cc -std=c99 -O2 -I. examples/draw_module.c -o build/draw_module -lm
 *   build/draw_module [DIR]        (DIR defaults to docs/figures; it must exist)
 *
 * writes DIR/module.svg      the module's planar development as implemented:
 *                            nodes A..G, elements, pivots, helical crease,
 *                            n_c and n_sp, H, H1, H2, l, beta, the end point;
 *                            standard and mirrored module at the default
 *                            H = 2 pi R, and H = pi R with a zoom on H1
 *        DIR/connectors.svg  SPC and TPC between two modules, reference and
 *                            a displacement-controlled equilibrium, with the
 *                            library's pair elongations (Eq. 15) and the
 *                            gap of the reconstructed nodes
 * Every coordinate comes from mft_model_init / mft_global_nodes /
 * mft_module_elongations / mft_connector_elongations / mft_newton.
 */
#define MFT_IMPLEMENTATION
#include "mft.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846

/* ---------------------------------------------------------------------
 * A small SVG writer: model units (mm) with y up, mapped by (ox, oy, sc).
 * ------------------------------------------------------------------- */
typedef struct svg {
    FILE  *f;
    double ox, oy, sc;
} svg;

static int svg_open(svg *g, const char *path, double w, double h)
{
    g->f = fopen(path, "w");
    if (!g->f) return 0;
    g->ox = g->oy = 0.0; g->sc = 1.0;
    fprintf(g->f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
                  "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" viewBox=\"0 0 %.0f %.0f\" "
                  "font-family=\"DejaVu Sans, Arial, sans-serif\">\n"
                  "<defs><marker id=\"ar\" viewBox=\"0 0 10 10\" refX=\"9\" refY=\"5\" markerWidth=\"7\" markerHeight=\"7\" "
                  "orient=\"auto-start-reverse\"><path d=\"M0,0 L10,5 L0,10 z\" fill=\"context-stroke\"/></marker>"
                  "<marker id=\"ak\" viewBox=\"0 0 10 10\" refX=\"9\" refY=\"5\" markerWidth=\"6\" markerHeight=\"6\" "
                  "orient=\"auto-start-reverse\"><path d=\"M0,0 L10,5 L0,10 z\" fill=\"#222\"/></marker></defs>\n"
                  "<rect x=\"0\" y=\"0\" width=\"%.0f\" height=\"%.0f\" fill=\"white\"/>\n",
            w, h, w, h, w, h);
    return 1;
}
static int svg_close(svg *g)
{
    int bad;
    fprintf(g->f, "</svg>\n");
    bad = ferror(g->f);
    return fclose(g->f) == 0 && !bad;
}
static double X(const svg *g, double z) { return g->ox + g->sc * z; }
static double Y(const svg *g, double s) { return g->oy - g->sc * s; }

static void poly(svg *g, const double *p, int n, const char *fill, const char *stroke, double sw, double op, const char *dash)
{
    int i;
    fprintf(g->f, "<polygon points=\"");
    for (i = 0; i < n; ++i) fprintf(g->f, "%.2f,%.2f ", X(g, p[2 * i]), Y(g, p[2 * i + 1]));
    fprintf(g->f, "\" fill=\"%s\" fill-opacity=\"%.2f\" stroke=\"%s\" stroke-width=\"%.2f\" stroke-linejoin=\"round\"%s%s%s/>\n",
            fill, op, stroke, sw, dash ? " stroke-dasharray=\"" : "", dash ? dash : "", dash ? "\"" : "");
}
static void line(svg *g, double z0, double s0, double z1, double s1, const char *col, double sw, const char *dash, int arrows)
{
    /* arrows: 0 none, 1 at the end, 2 at both ends; coloured heads ("ar") */
    fprintf(g->f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"%s\" stroke-width=\"%.2f\"%s%s%s%s%s/>\n",
            X(g, z0), Y(g, s0), X(g, z1), Y(g, s1), col, sw, dash ? " stroke-dasharray=\"" : "", dash ? dash : "",
            dash ? "\"" : "", arrows >= 1 ? " marker-end=\"url(#ak)\"" : "", arrows >= 2 ? " marker-start=\"url(#ak)\"" : "");
}
static void text_px(svg *g, double x, double y, double size, const char *anchor, const char *col, const char *t)
{
    fprintf(g->f, "<text x=\"%.1f\" y=\"%.1f\" font-size=\"%.1f\" text-anchor=\"%s\" fill=\"%s\">%s</text>\n", x, y, size,
            anchor, col, t);
}
/* text at a model point, offset (dx, dy) pixels */
static void text_at(svg *g, double z, double s, double dx, double dy, double size, const char *anchor, const char *col,
                    const char *t)
{
    text_px(g, X(g, z) + dx, Y(g, s) + dy, size, anchor, col, t);
}
static void dot(svg *g, double z, double s, double r, const char *fill)
{
    fprintf(g->f, "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"%.2f\" fill=\"%s\" stroke=\"white\" stroke-width=\"0.8\"/>\n", X(g, z),
            Y(g, s), r, fill);
}
/* pivot symbol: an open circle on a small hatched support */
static void pivot(svg *g, double z, double s)
{
    double x = X(g, z), y = Y(g, s);
    int i;
    fprintf(g->f, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"6\" fill=\"white\" stroke=\"#000\" stroke-width=\"1.6\"/>\n", x, y);
    fprintf(g->f, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"2\" fill=\"#000\"/>\n", x, y);
    fprintf(g->f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#000\" stroke-width=\"1.4\"/>\n", x - 12, y - 10,
            x - 12, y + 10);
    for (i = -2; i <= 2; ++i)
        fprintf(g->f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#000\" stroke-width=\"0.8\"/>\n", x - 12,
                y + 4.0 * i, x - 17, y + 4.0 * i + 4);
    fprintf(g->f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#000\" stroke-width=\"1\"/>\n", x - 12, y, x - 6, y);
}
/* a dimension line between two model points, offset by (nx, ny) pixels */
static void dim(svg *g, double z0, double s0, double z1, double s1, double ox, double oy, const char *label, double tdx,
                double tdy, const char *anchor)
{
    double x0 = X(g, z0) + ox, y0 = Y(g, s0) + oy, x1 = X(g, z1) + ox, y1 = Y(g, s1) + oy;
    fprintf(g->f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#999\" stroke-width=\"0.6\"/>\n", X(g, z0), Y(g, s0),
            x0, y0);
    fprintf(g->f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#999\" stroke-width=\"0.6\"/>\n", X(g, z1), Y(g, s1),
            x1, y1);
    fprintf(g->f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#222\" stroke-width=\"1\" marker-start=\"url(#ak)\" "
                  "marker-end=\"url(#ak)\"/>\n",
            x0, y0, x1, y1);
    text_px(g, 0.5 * (x0 + x1) + tdx, 0.5 * (y0 + y1) + tdy, 13, anchor, "#222", label);
}

#define COL_EL1 "#c9d6e8"
#define COL_EL2 "#efd9b4"
#define COL_CREASE "#7b2d8b"
#define COL_NC "#1a7f37"
#define COL_NSP "#c2410c"
#define COL_OPEN "#d62728"
#define EXAGGERATE 3.0
#define SUB(t) "<tspan baseline-shift=\"sub\" font-size=\"0.75em\">" t "</tspan>"

static const double *nd(const double *Xn, int m, int k) { return Xn + (m * MFT_NODES + k) * 2; }

static void element_polys(svg *g, const double *Xn, int m, double op, const char *dash)
{
    double p[8];
    int i;
    static const int e1[4] = {MFT_NODE_A, MFT_NODE_B, MFT_NODE_C, MFT_NODE_D};
    static const int e2[3] = {MFT_NODE_E, MFT_NODE_F, MFT_NODE_G};
    for (i = 0; i < 4; ++i) { p[2 * i] = nd(Xn, m, e1[i])[0]; p[2 * i + 1] = nd(Xn, m, e1[i])[1]; }
    poly(g, p, 4, dash ? "none" : COL_EL1, dash ? "#888" : "#4a5a70", dash ? 0.8 : 1.0, op, dash);
    for (i = 0; i < 3; ++i) { p[2 * i] = nd(Xn, m, e2[i])[0]; p[2 * i + 1] = nd(Xn, m, e2[i])[1]; }
    poly(g, p, 3, dash ? "none" : COL_EL2, dash ? "#888" : "#7a6030", dash ? 0.8 : 1.0, op, dash);
}

/* One annotated module (model with N = 1), reference state; the module's
 * handedness comes from the model (sig = +1 standard, -1 mirrored). */
static void draw_module_panel(svg *g, const mft_model *M, const char *title, double title_y)
{
    double q[4 * MFT_MAX_MODULES], Xn[MFT_NODES * 2];
    const double *A, *B, *C, *D, *G;
    int sg = M->sig[0];
    double mid[2], nc[2], ns[2], L = 1.3, P[2], t;
    char buf[256];
    memset(q, 0, sizeof q);
    mft_global_nodes(M, q, Xn);
    A = nd(Xn, 0, MFT_NODE_A); B = nd(Xn, 0, MFT_NODE_B); C = nd(Xn, 0, MFT_NODE_C);
    D = nd(Xn, 0, MFT_NODE_D); G = nd(Xn, 0, MFT_NODE_G);
    text_px(g, X(g, 0.5 * M->l), title_y, 15, "middle", "black", title);
    element_polys(g, Xn, 0, 1.0, NULL);
    /* crease D/E -> C/F */
    line(g, D[0], D[1], C[0], C[1], COL_CREASE, 3.2, NULL, 0);
    /* element names: element 1 at its centroid, element 2 near G */
    text_at(g, 0.5 * M->l, 0.25 * (A[1] + B[1] + C[1] + D[1]) - sg * 0.8, 0, 0, 12, "middle", "#333", "element 1");
    text_at(g, 0.5 * M->l, 0.25 * (A[1] + B[1] + C[1] + D[1]) - sg * 0.8, 0, 14, 11, "middle", "#333", "A-B-C-D");
    text_at(g, 0.28 * M->l, G[1] - sg * 0.9, 0, 0, 12, "middle", "#333", "element 2");
    text_at(g, 0.28 * M->l, G[1] - sg * 0.9, 0, 14, 11, "middle", "#333", "E-F-G");
    /* n_c and n_sp on the crease, as the code uses them: computed in the
     * standard frame, so a mirrored module shows their reflection s -> -s */
    t = 0.35;
    mid[0] = D[0] + t * (C[0] - D[0]); mid[1] = D[1] + t * (C[1] - D[1]);
    nc[0] = M->cb; nc[1] = sg * M->sb;
    ns[0] = -M->sb; ns[1] = sg * M->cb;
    fprintf(g->f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"%s\" stroke-width=\"2.6\" marker-end=\"url(#ar)\"/>\n",
            X(g, mid[0]), Y(g, mid[1]), X(g, mid[0] + L * nc[0]), Y(g, mid[1] + L * nc[1]), COL_NC);
    fprintf(g->f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"%s\" stroke-width=\"2.6\" marker-end=\"url(#ar)\"/>\n",
            X(g, mid[0]), Y(g, mid[1]), X(g, mid[0] + L * ns[0]), Y(g, mid[1] + L * ns[1]), COL_NSP);
    text_at(g, mid[0] + L * nc[0], mid[1] + L * nc[1], -6, sg > 0 ? -6 : 16, 15, "end", COL_NC, "n" SUB("c"));
    text_at(g, mid[0] + L * ns[0], mid[1] + L * ns[1], -6, sg > 0 ? 2 : 12, 15, "end", COL_NSP, "n" SUB("sp"));
    /* crease label, along the crease on the element-1 side */
    {
        double tt = 0.70, pz = D[0] + tt * (C[0] - D[0]), ps = D[1] + tt * (C[1] - D[1]);
        double ang = -atan2(C[1] - D[1], C[0] - D[0]) * 180.0 / PI, ox = 9.0 * M->sb, oy = 9.0 * M->cb * sg;
        fprintf(g->f, "<text x=\"%.1f\" y=\"%.1f\" font-size=\"10.5\" text-anchor=\"middle\" fill=\"%s\" transform=\"rotate(%.1f %.1f %.1f)\">"
                      "a = l/cos&#946; = %.2f</text>\n",
                X(g, pz) + ox, Y(g, ps) + oy + 4, COL_CREASE, ang, X(g, pz) + ox, Y(g, ps) + oy + 4, M->a);
    }
    /* beta: the angle between the z direction and the crease, at D */
    {
        double r = 1.1, a1 = sg * M->beta;
        fprintf(g->f, "<path d=\"M %.1f %.1f A %.1f %.1f 0 0 %d %.1f %.1f\" fill=\"none\" stroke=\"#222\" stroke-width=\"1\"/>\n",
                X(g, D[0] + r), Y(g, D[1]), r * g->sc, r * g->sc, sg > 0 ? 0 : 1, X(g, D[0] + r * cos(a1)), Y(g, D[1] + r * sin(a1)));
        line(g, D[0], D[1], D[0] + 1.5, D[1], "#222", 0.8, "3,2", 0);
        snprintf(buf, sizeof buf, "&#946; = %.0f&#176;", M->beta * 180.0 / PI);
        text_at(g, D[0] + 1.3 * cos(0.5 * a1), D[1] + 1.3 * sin(0.5 * a1), 3, 5, 12, "start", "#222", buf);
    }
    /* nodes with labels and coordinates (global frame, q = 0) */
    dot(g, A[0], A[1], 3.5, "#000");
    dot(g, B[0], B[1], 3.5, "#000");
    dot(g, C[0], C[1], 3.5, "#000");
    dot(g, D[0], D[1], 3.5, "#000");
    dot(g, G[0], G[1], 3.5, "#000");
    snprintf(buf, sizeof buf, "A (%.0f, %.0f)", A[0], A[1]);
    text_at(g, A[0], A[1], -22, sg > 0 ? 18 : -10, 12, "end", "#000", buf);
    snprintf(buf, sizeof buf, "B (%.1f, %.0f)", B[0], B[1]);
    text_at(g, B[0], B[1], 6, sg > 0 ? 18 : -10, 12, "start", "#000", buf);
    snprintf(buf, sizeof buf, "C = F (%.1f, %.3f)", C[0], C[1]);
    text_at(g, C[0], C[1], 8, sg > 0 ? -8 : 18, 12, "start", "#000", buf);
    snprintf(buf, sizeof buf, "D = E (0, %.3f)", D[1]);
    text_at(g, D[0], D[1], -8, -7, 12, "end", "#000", buf);
    snprintf(buf, sizeof buf, "G (0, %.3f)", G[1]);
    text_at(g, G[0], G[1], -22, sg > 0 ? -8 : 18, 12, "end", "#000", buf);
    text_at(g, A[0], A[1], -22, sg > 0 ? 32 : -24, 10, "end", "#555", "pivot of element 1");
    text_at(g, G[0], G[1], -22, sg > 0 ? -22 : 32, 10, "end", "#555", "pivot of element 2");
    pivot(g, A[0], A[1]);
    pivot(g, G[0], G[1]);
    /* end point P on face B-C */
    P[0] = B[0] + (M->end_s / M->H) * (C[0] - B[0]);
    P[1] = B[1] + (M->end_s / M->H) * (C[1] - B[1]);
    fprintf(g->f, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"5\" fill=\"none\" stroke=\"#000\" stroke-width=\"1.6\"/>\n", X(g, P[0]), Y(g, P[1]));
    dot(g, P[0], P[1], 2.0, "#000");
    text_at(g, P[0], P[1], 9, 4, 12, "start", "#000", "P = end point");
    text_at(g, P[0], P[1], 9, 18, 10, "start", "#555", "(s = H/2 on face B-C,");
    text_at(g, P[0], P[1], 9, 30, 10, "start", "#555", "used on module N&#8722;1)");
    /* dimensions: l always below the module, H right, H1 and H2 left */
    snprintf(buf, sizeof buf, "l = %.1f", M->l);
    if (sg > 0) dim(g, A[0], A[1], B[0], B[1], 0, 44, buf, 0, 16, "middle");
    else dim(g, G[0], G[1], C[0], C[1], 0, 44, buf, 0, 16, "middle");
    snprintf(buf, sizeof buf, "H = %.3f", M->H);
    dim(g, B[0], B[1], C[0], C[1], 165, 0, buf, 6, 4, "start");
    snprintf(buf, sizeof buf, "H" SUB("1") " = %.3f", M->H1);
    dim(g, A[0], A[1], D[0], D[1], -135, 0, buf, -6, 4, "end");
    dim(g, D[0], D[1], G[0], G[1], -135, 0, "H" SUB("2") " = l tan&#946;", -6, -2, "end");
    snprintf(buf, sizeof buf, "= %.3f", M->H2);
    text_px(g, X(g, D[0]) - 141, 0.5 * (Y(g, D[1]) + Y(g, G[1])) + 13, 12, "end", "#222", buf);
}

static void axes_glyph(svg *g, double z, double s, int sg)
{
    line(g, z, s, z + 1.2, s, "#222", 1.2, NULL, 1);
    line(g, z, s, z, s + sg * 1.2, "#222", 1.2, NULL, 1);
    text_at(g, z + 1.2, s, 4, 4, 12, "start", "#222", "z");
    text_at(g, z, s + sg * 1.2, -4, sg > 0 ? -4 : 14, 12, "end", "#222", "s");
}

static int write_module_svg(const char *path)
{
    mft_config c;
    mft_model Ms, Mm, Md;
    svg g;
    char msg[200], buf[640];
    double sc = 34.0, top = 150.0, W = 1660.0, Hpx;
    int st;
    memset(&c, 0, sizeof c);
    c.n_modules = 1;
    c.H_factor = 2.0;
    st = mft_model_init(&Ms, &c, msg, sizeof msg);
    c.hand[0] = MFT_HAND_MIRRORED;
    if (st == MFT_OK) st = mft_model_init(&Mm, &c, msg, sizeof msg);
    memset(&c, 0, sizeof c);
    c.n_modules = 1;
    c.H_factor = 1.0;
    if (st == MFT_OK) st = mft_model_init(&Md, &c, msg, sizeof msg);
    if (st != MFT_OK) { fprintf(stderr, "draw_module: %s (%s)\n", mft_result_string(st), msg); return 0; }
    Hpx = top + Ms.H * sc + 120.0;
    if (!svg_open(&g, path, W, Hpx)) return 0;
    g.sc = sc;
    text_px(&g, W / 2, 28, 19, "middle", "black", "The MFT module as implemented in mft.h (planar development, reference state q = 0, lengths in mm)");
    snprintf(buf, sizeof buf,
             "(a), (b) at the default H = 2&#960;R = %.3f mm (the full development of the tube); panel (c) is H = &#960;R, a reading-study variant, "
             "where H" SUB("1") " is 48 &#956;m. R = %.0f, l = %.1f, &#946; = %.0f&#176;.",
             Ms.H, Ms.R, Ms.l, Ms.beta * 180 / PI);
    text_px(&g, W / 2, 52, 13, "middle", "#333", buf);
    text_px(&g, W / 2, 70, 13, "middle", "#333",
            "Element 1 rotates by &#966;" SUB("1") " about A, element 2 by &#966;" SUB("2") " about G; u enters g_C, g_F only (clamped chain); "
            "the helical BiPlan joins edge D-C to edge E-F: w" SUB("0") " at D/E, w" SUB("a") " at C/F, opening measured along n" SUB("sp") ".");
    text_px(&g, W / 2, 88, 13, "middle", "#333",
            "A mirrored module is computed in the standard frame and reflected s &#8594; &#8722;s, so its n" SUB("c") " and n" SUB("sp") " are the reflected vectors.");
    /* (a) standard */
    g.ox = 250.0; g.oy = top + Ms.H * sc;
    draw_module_panel(&g, &Ms, "(a) standard module, H = 2&#960;R", top - 34);
    axes_glyph(&g, -6.5, -1.2, 1);
    /* (b) mirrored: s in [-H, 0] */
    g.ox = 850.0; g.oy = top;
    draw_module_panel(&g, &Mm, "(b) mirrored module (s &#8594; &#8722;s), H = 2&#960;R", top - 34);
    /* (c) H = pi R, same scale, with a zoom on H1 */
    {
        double q[4], Xn[MFT_NODES * 2], p[8], bx, by, bw = 210, bh = 150;
        const double *A, *B, *C, *D, *G;
        int i;
        static const int e1[4] = {MFT_NODE_A, MFT_NODE_B, MFT_NODE_C, MFT_NODE_D};
        static const int e2[3] = {MFT_NODE_E, MFT_NODE_F, MFT_NODE_G};
        svg h;
        memset(q, 0, sizeof q);
        mft_global_nodes(&Md, q, Xn);
        A = nd(Xn, 0, MFT_NODE_A); B = nd(Xn, 0, MFT_NODE_B); C = nd(Xn, 0, MFT_NODE_C);
        D = nd(Xn, 0, MFT_NODE_D); G = nd(Xn, 0, MFT_NODE_G);
        g.ox = 1340.0; g.oy = top + Md.H * sc;
        text_px(&g, X(&g, 0.5 * Md.l), top - 34, 15, "middle", "black", "(c) H = &#960;R, same scale");
        element_polys(&g, Xn, 0, 1.0, NULL);
        line(&g, D[0], D[1], C[0], C[1], COL_CREASE, 3.2, NULL, 0);
        pivot(&g, A[0], A[1]);
        pivot(&g, G[0], G[1]);
        dot(&g, B[0], B[1], 3.5, "#000");
        dot(&g, C[0], C[1], 3.5, "#000");
        text_at(&g, A[0], A[1], -22, 18, 12, "end", "#000", "A, D = E");
        text_at(&g, B[0], B[1], 6, 18, 12, "start", "#000", "B");
        text_at(&g, C[0], C[1], 8, -6, 12, "start", "#000", "C = F");
        text_at(&g, G[0], G[1], -22, -6, 12, "end", "#000", "G");
        snprintf(buf, sizeof buf, "H = &#960;R = %.3f", Md.H);
        dim(&g, B[0], B[1], C[0], C[1], 40, 0, buf, 6, 4, "start");
        text_at(&g, 0.3 * Md.l, 0.78 * Md.H, 0, 0, 12, "middle", "#333", "element 2");
        text_at(&g, 0.72 * Md.l, 0.25 * Md.H, 0, 0, 12, "middle", "#333", "element 1");
        /* zoom box around A and D/E, x20 */
        bx = X(&g, 0.0) - 90; by = Y(&g, 0.0) + 56;
        fprintf(g.f, "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"none\" stroke=\"#c00\" stroke-width=\"1.2\"/>\n",
                X(&g, -0.12), Y(&g, 0.16), 0.34 * sc, 0.26 * sc);
        fprintf(g.f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#c00\" stroke-width=\"0.8\"/>\n", X(&g, -0.12),
                Y(&g, -0.10), bx + 30, by);
        fprintf(g.f, "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"#fff\" stroke=\"#c00\" stroke-width=\"1.2\"/>\n", bx, by,
                bw, bh);
        h = g;
        h.sc = 20.0 * sc;
        h.ox = bx + 70;
        h.oy = by + bh - 30;
        fprintf(g.f, "<clipPath id=\"zc\"><rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\"/></clipPath><g clip-path=\"url(#zc)\">\n", bx,
                by, bw, bh);
        for (i = 0; i < 4; ++i) { p[2 * i] = nd(Xn, 0, e1[i])[0]; p[2 * i + 1] = nd(Xn, 0, e1[i])[1]; }
        poly(&h, p, 4, COL_EL1, "#4a5a70", 1.0, 1.0, NULL);
        for (i = 0; i < 3; ++i) { p[2 * i] = nd(Xn, 0, e2[i])[0]; p[2 * i + 1] = nd(Xn, 0, e2[i])[1]; }
        poly(&h, p, 3, COL_EL2, "#7a6030", 1.0, 1.0, NULL);
        line(&h, D[0], D[1], C[0], C[1], COL_CREASE, 3.0, NULL, 0);
        dot(&h, A[0], A[1], 3.5, "#000");
        dot(&h, D[0], D[1], 3.5, "#000");
        fprintf(g.f, "</g>\n");
        text_at(&h, A[0], A[1], -8, 4, 12, "end", "#000", "A");
        text_at(&h, D[0], D[1], -8, 4, 12, "end", "#000", "D = E");
        snprintf(buf, sizeof buf, "H" SUB("1") " = %.4f", Md.H1);
        line(&h, 0.15, 0.0, 0.15, Md.H1, "#222", 1.0, NULL, 2);
        line(&h, 0.0, Md.H1, 0.17, Md.H1, "#999", 0.6, "2,2", 0);
        text_at(&h, 0.155, 0.5 * Md.H1, 4, 4, 11, "start", "#000", buf);
        text_px(&g, bx + 6, by + 14, 11, "start", "#c00", "zoom &#215;20");
        text_px(&g, bx + bw / 2, by + bh + 16, 11, "middle", "#333", "H" SUB("1") " = &#960;R &#8722; l tan&#946; &#8776; 48 &#956;m:");
        text_px(&g, bx + bw / 2, by + bh + 30, 11, "middle", "#333", "element 1 is almost a triangle and");
        text_px(&g, bx + bw / 2, by + bh + 44, 11, "middle", "#333", "TPC pair 1 is 48 &#956;m long");
    }
    /* legend */
    {
        double y = Hpx - 16, x = 40;
        fprintf(g.f, "<rect x=\"%.0f\" y=\"%.0f\" width=\"22\" height=\"12\" fill=\"%s\" stroke=\"#4a5a70\"/>\n", x, y - 10, COL_EL1);
        text_px(&g, x + 28, y, 12, "start", "#222", "element 1 (rigid)");
        x += 150;
        fprintf(g.f, "<rect x=\"%.0f\" y=\"%.0f\" width=\"22\" height=\"12\" fill=\"%s\" stroke=\"#7a6030\"/>\n", x, y - 10, COL_EL2);
        text_px(&g, x + 28, y, 12, "start", "#222", "element 2 (rigid)");
        x += 150;
        fprintf(g.f, "<line x1=\"%.0f\" y1=\"%.0f\" x2=\"%.0f\" y2=\"%.0f\" stroke=\"%s\" stroke-width=\"3.2\"/>\n", x, y - 4, x + 22, y - 4, COL_CREASE);
        text_px(&g, x + 28, y, 12, "start", "#222", "helical crease D/E &#8594; C/F (BiPlan)");
        x += 260;
        fprintf(g.f, "<circle cx=\"%.0f\" cy=\"%.0f\" r=\"6\" fill=\"white\" stroke=\"#000\" stroke-width=\"1.6\"/>\n", x + 8, y - 4);
        text_px(&g, x + 20, y, 12, "start", "#222", "pivot");
        x += 70;
        text_px(&g, x, y, 12, "start", "#222",
                "constraints g" SUB("C") " = (r" SUB("C") " &#8722; r" SUB("0,C") ")&#183;n" SUB("c") " = 0 and the same for F (Eq. 18) "
                "leave one internal degree of freedom per module");
    }
    return svg_close(&g);
}

/* ---------------------------------------------------------------------
 * Connectors: two modules joined by an SPC or a TPC.
 * ------------------------------------------------------------------- */
typedef struct state2 {
    mft_model M;
    double    x[256];
    double    X0[2 * MFT_NODES * 2], X1[2 * MFT_NODES * 2];
    double    w[4], wm[2][2];
    int       np, status;
    double    reaction;
} state2;

/* Two modules at H = 2 pi R, connector type con; the deformed state is the
 * equilibrium at a prescribed axial end displacement uz (MFT_CONTROL_DISP). */
static int solve_pair(state2 *S, int con, double uz)
{
    mft_config c;
    mft_load L;
    mft_solve_info inf;
    double q0[4 * MFT_MAX_MODULES];
    char msg[200];
    int st, nx;
    memset(&c, 0, sizeof c);
    c.n_modules = 2;
    c.H_factor = 2.0;
    c.connector[0] = con;
    st = mft_model_init(&S->M, &c, msg, sizeof msg);
    if (st != MFT_OK) { fprintf(stderr, "draw_module: %s (%s)\n", mft_result_string(st), msg); return st; }
    nx = mft_model_nx(&S->M, MFT_CONTROL_DISP);
    if (nx > 256) return MFT_ERR_CAPACITY;
    /* the unloaded reference relaxation only gives the start point here: the
     * state drawn is the displacement-controlled solve below, which must
     * converge (with a TPC at interface 0 mft_reference does not always
     * reach tol_res from q = 0; reported, not hidden) */
    st = mft_reference(&S->M, MFT_CONTROL_DISP, S->x, &inf);
    if (st != MFT_OK && st != MFT_ERR_NOT_CONVERGED) {
        fprintf(stderr, "draw_module: reference solve: %s\n", mft_result_string(st));
        return st;
    }
    if (st != MFT_OK)
        fprintf(stderr, "draw_module: note: %s reference relaxation stopped at |r| = %.2g (used only as a start point)\n",
                con == MFT_CON_SPC ? "SPC" : "TPC", inf.res_norm);
    memset(&L, 0, sizeof L);
    L.control = MFT_CONTROL_DISP;
    L.uz = uz;
    st = mft_newton(&S->M, &L, S->x, NULL, &inf, NULL);
    S->status = st;
    if (st != MFT_OK) { fprintf(stderr, "draw_module: solve failed: %s\n", mft_result_string(st)); return st; }
    printf("%s pair at uz = %.2f mm: converged in %d iterations, |r| = %.1e\n", con == MFT_CON_SPC ? "SPC" : "TPC", uz,
           inf.iterations, inf.res_norm);
    S->reaction = -S->x[nx - 1];
    memset(q0, 0, sizeof q0);
    mft_global_nodes(&S->M, q0, S->X0);
    mft_global_nodes(&S->M, S->x, S->X1);
    S->np = mft_connector_elongations(&S->M, S->x, 0, S->w);
    mft_module_elongations(&S->M, S->x, 0, S->wm[0]);
    mft_module_elongations(&S->M, S->x, 1, S->wm[1]);
    return MFT_OK;
}

/* distance of point p beyond the line through a, b (towards +z side) */
static double gap_to(const double *a, const double *b, const double *p)
{
    double tz = b[0] - a[0], ts = b[1] - a[1], n = sqrt(tz * tz + ts * ts);
    /* unit normal pointing downstream (+z for a vertical face) */
    double nz = ts / n, ns = -tz / n;
    return (p[0] - a[0]) * nz + (p[1] - a[1]) * ns;
}

static void connector_panel(svg *g, const state2 *S, const char *title, double px, double py, double sc)
{
    const mft_model *M = &S->M;
    double p[16], gA, gD, gE, gG, ex = EXAGGERATE; /* exaggeration of displacements for the picture */
    double Xe[2 * MFT_NODES * 2];
    int i, j;
    char buf[300];
    /* exaggerate: X = X0 + ex (X1 - X0), stated in the caption */
    for (i = 0; i < 2 * MFT_NODES * 2; ++i) Xe[i] = S->X0[i] + ex * (S->X1[i] - S->X0[i]);
    g->sc = sc;
    g->ox = px + 90;
    g->oy = py + M->H * sc;
    text_px(g, X(g, M->l), py - 44, 15, "middle", "black", title);
    /* reference outline, dashed */
    for (j = 0; j < 2; ++j) element_polys(g, S->X0, j, 1.0, "4,3");
    for (j = 0; j < 2; ++j) element_polys(g, Xe, j, 0.85, NULL);
    /* the circular fold strip(s): between face B-C of module 0 and face A-D/E-G of module 1 */
    if (S->np == 1) {
        const double *b = nd(Xe, 0, MFT_NODE_B), *cc = nd(Xe, 0, MFT_NODE_C), *a = nd(Xe, 1, MFT_NODE_A), *gg = nd(Xe, 1, MFT_NODE_G);
        p[0] = b[0]; p[1] = b[1]; p[2] = cc[0]; p[3] = cc[1]; p[4] = gg[0]; p[5] = gg[1]; p[6] = a[0]; p[7] = a[1];
        poly(g, p, 4, COL_OPEN, COL_OPEN, 1.2, 0.35, NULL);
    } else {
        const double *b = nd(Xe, 0, MFT_NODE_B), *cc = nd(Xe, 0, MFT_NODE_C), *a = nd(Xe, 1, MFT_NODE_A), *d = nd(Xe, 1, MFT_NODE_D),
                     *e = nd(Xe, 1, MFT_NODE_E), *gg = nd(Xe, 1, MFT_NODE_G);
        double sd = d[1];
        /* pair 1 over s in [0, H1] (element 1), pair 2 over [H1, H] (element 2) */
        p[0] = b[0]; p[1] = b[1];
        p[2] = b[0] + (cc[0] - b[0]) * (sd - b[1]) / (cc[1] - b[1]); p[3] = sd;
        p[4] = d[0]; p[5] = d[1]; p[6] = a[0]; p[7] = a[1];
        poly(g, p, 4, COL_OPEN, COL_OPEN, 1.2, 0.35, NULL);
        p[0] = b[0] + (cc[0] - b[0]) * (e[1] - b[1]) / (cc[1] - b[1]); p[1] = e[1];
        p[2] = cc[0]; p[3] = cc[1]; p[4] = gg[0]; p[5] = gg[1]; p[6] = e[0]; p[7] = e[1];
        poly(g, p, 4, "#ff7f0e", "#ff7f0e", 1.2, 0.35, NULL);
    }
    /* the helical BiPlan strips D-C-F-E (their opening w0 -> wa) */
    for (j = 0; j < 2; ++j) {
        static const int hs[4] = {MFT_NODE_D, MFT_NODE_C, MFT_NODE_F, MFT_NODE_E};
        for (i = 0; i < 4; ++i) { p[2 * i] = nd(Xe, j, hs[i])[0]; p[2 * i + 1] = nd(Xe, j, hs[i])[1]; }
        poly(g, p, 4, COL_CREASE, COL_CREASE, 0.8, 0.30, NULL);
    }
    /* crease lines */
    for (j = 0; j < 2; ++j) {
        line(g, nd(Xe, j, MFT_NODE_D)[0], nd(Xe, j, MFT_NODE_D)[1], nd(Xe, j, MFT_NODE_C)[0], nd(Xe, j, MFT_NODE_C)[1], COL_CREASE, 2.0, NULL, 0);
        line(g, nd(Xe, j, MFT_NODE_E)[0], nd(Xe, j, MFT_NODE_E)[1], nd(Xe, j, MFT_NODE_F)[0], nd(Xe, j, MFT_NODE_F)[1], COL_CREASE, 2.0, NULL, 0);
        pivot(g, nd(Xe, j, MFT_NODE_A)[0], nd(Xe, j, MFT_NODE_A)[1]);
        pivot(g, nd(Xe, j, MFT_NODE_G)[0], nd(Xe, j, MFT_NODE_G)[1]);
        text_at(g, nd(Xe, j, MFT_NODE_B)[0] - 0.5 * M->l, 0.25 * M->H, 0, 0, 12, "middle", "#333", j == 0 ? "module k" : "module n");
        text_at(g, nd(Xe, j, MFT_NODE_B)[0] - 0.5 * M->l, 0.25 * M->H, 0, 14, 10, "middle", "#555", j == 0 ? "(upstream, 0)" : "(downstream, 1)");
    }
    /* node labels on module 1's upstream face and module 0's downstream face */
    text_at(g, nd(Xe, 1, MFT_NODE_A)[0], nd(Xe, 1, MFT_NODE_A)[1], 9, 18, 11, "start", "#000", "A");
    text_at(g, nd(Xe, 1, MFT_NODE_D)[0], nd(Xe, 1, MFT_NODE_D)[1], 6, -4, 11, "start", "#000", "D=E");
    text_at(g, nd(Xe, 1, MFT_NODE_G)[0], nd(Xe, 1, MFT_NODE_G)[1], 9, -8, 11, "start", "#000", "G");
    text_at(g, nd(Xe, 0, MFT_NODE_B)[0], nd(Xe, 0, MFT_NODE_B)[1], -4, 16, 11, "end", "#000", "B");
    text_at(g, nd(Xe, 0, MFT_NODE_C)[0], nd(Xe, 0, MFT_NODE_C)[1], -4, -6, 11, "end", "#000", "C=F");
    /* the pairs, as brackets to the right of the interface, with x_l = 0 at the element's pivot */
    {
        double zcol = 0.0;
        char w0s[200], w1s[200];
        for (i = 0; i < 2 * MFT_NODES; ++i) if (Xe[2 * i] > zcol) zcol = Xe[2 * i];
        zcol += 1.0;
        gA = gap_to(nd(S->X1, 0, MFT_NODE_B), nd(S->X1, 0, MFT_NODE_C), nd(S->X1, 1, MFT_NODE_A));
        gD = gap_to(nd(S->X1, 0, MFT_NODE_B), nd(S->X1, 0, MFT_NODE_C), nd(S->X1, 1, MFT_NODE_D));
        gE = gap_to(nd(S->X1, 0, MFT_NODE_B), nd(S->X1, 0, MFT_NODE_C), nd(S->X1, 1, MFT_NODE_E));
        gG = gap_to(nd(S->X1, 0, MFT_NODE_B), nd(S->X1, 0, MFT_NODE_C), nd(S->X1, 1, MFT_NODE_G));
        if (S->np == 1) {
            double zr = zcol;
            line(g, zr, 0.0, zr, M->H, COL_OPEN, 1.4, NULL, 2);
            text_at(g, zr, 0.0, 6, 4, 12, "start", COL_OPEN, "x = 0");
            text_at(g, zr, M->H, 6, 4, 12, "start", COL_OPEN, "x = H");
            text_at(g, zr, 0.5 * M->H, 8, -40, 13, "start", COL_OPEN, "one pair, x &#8712; [0, H]");
            text_at(g, zr, 0.5 * M->H, 8, -22, 12, "start", "#222", "w(x) = &#947; &#8722; x tan &#966;" SUB("1") "(n)");
            snprintf(w0s, sizeof w0s, "library: w(0) = %.4f, w(H) = %.4f", S->w[0], S->w[1]);
            text_at(g, zr, 0.5 * M->H, 8, 8, 11, "start", "#222", w0s);
            snprintf(w1s, sizeof w1s, "&#947; = %.4f, &#966;" SUB("1") "(n) = %.2e", S->x[3 * M->N], S->x[3 * 1 + 1]);
            text_at(g, zr, 0.5 * M->H, 8, 22, 11, "start", "#222", w1s);
            snprintf(w1s, sizeof w1s, "reconstructed gap: %.4f at A, %.4f at G", gA, gG);
            text_at(g, zr, 0.5 * M->H, 8, 44, 11, "start", "#555", w1s);
            snprintf(w1s, sizeof w1s, "(= &#947; &#8722; u(k), u(k) = %.4f)", S->x[0]);
            text_at(g, zr, 0.5 * M->H, 8, 58, 11, "start", "#555", w1s);
            snprintf(w1s, sizeof w1s, "H" SUB("SPC") ": rotation &#966;" SUB("1") "(k) = %.4f about A(k)", S->x[1]);
            text_at(g, zr, 0.5 * M->H, 8, 80, 11, "start", "#555", w1s);
        } else {
            double zr = zcol, h1 = M->H1;
            line(g, zr, 0.0, zr, h1, COL_OPEN, 1.4, NULL, 2);
            line(g, zr, h1, zr, M->H, "#ff7f0e", 1.4, NULL, 2);
            text_at(g, zr, 0.0, 6, 4, 12, "start", COL_OPEN, "x" SUB("1") " = 0 (at A)");
            text_at(g, zr, h1, 6, 14, 12, "start", COL_OPEN, "x" SUB("1") " = H" SUB("1"));
            text_at(g, zr, h1, 6, -4, 12, "start", "#c05a00", "x" SUB("2") " = H" SUB("2"));
            text_at(g, zr, M->H, 6, 4, 12, "start", "#c05a00", "x" SUB("2") " = 0 (at G)");
            text_at(g, zr, 0.5 * h1, 8, -34, 13, "start", COL_OPEN, "pair 1, x" SUB("1") " &#8712; [0, H" SUB("1") "]");
            snprintf(w0s, sizeof w0s, "library: w = %.4f &#8594; %.4f", S->w[0], S->w[1]);
            text_at(g, zr, 0.5 * h1, 8, -18, 11, "start", "#222", w0s);
            snprintf(w1s, sizeof w1s, "reconstructed gap: %.4f at A, %.4f at D", gA, gD);
            text_at(g, zr, 0.5 * h1, 8, -4, 11, "start", "#555", w1s);
            text_at(g, zr, 0.5 * (h1 + M->H), 8, -34, 13, "start", "#c05a00", "pair 2, x" SUB("2") " &#8712; [0, H" SUB("2") "]");
            snprintf(w0s, sizeof w0s, "library: w = %.4f &#8594; %.4f", S->w[2], S->w[3]);
            text_at(g, zr, 0.5 * (h1 + M->H), 8, -18, 11, "start", "#222", w0s);
            snprintf(w1s, sizeof w1s, "reconstructed gap: %.4f at G, %.4f at E", gG, gE);
            text_at(g, zr, 0.5 * (h1 + M->H), 8, -4, 11, "start", "#555", w1s);
            text_at(g, zr, 0.5 * (h1 + M->H), 8, 18, 12, "start", "#222",
                    "w(x" SUB("&#8467;") ") = &#947; + x" SUB("&#8467;") "[tan &#966;" SUB("&#8467;") "(n) &#8722; tan &#966;" SUB("&#8467;") "(k)]");
            snprintf(w1s, sizeof w1s, "&#947; = %.4f, &#966;" SUB("1") "(n) = %.4f, &#966;" SUB("2") "(n) = %.4f", S->x[3 * M->N], S->x[4],
                     S->x[5]);
            text_at(g, zr, 0.5 * (h1 + M->H), 8, 34, 11, "start", "#222", w1s);
            text_at(g, zr, 0.5 * (h1 + M->H), 8, 52, 11, "start", "#555", "H" SUB("TPC") " = I: no rotation carried");
        }
    }
    snprintf(buf, sizeof buf, "prescribed end uz = 0.5 mm, reaction %.3f N; helical w" SUB("a") " = %.3f (k), %.3f (n)", S->reaction,
             S->wm[0][1], S->wm[1][1]);
    text_px(g, X(g, 0.0), py + M->H * sc + 40, 12, "start", "#222", buf);
    /* what the two numbers above say, in words */
    if (S->np == 1) {
        text_px(g, X(g, 0.0), py + M->H * sc + 62, 12, "start", "#a00",
                "The reconstructed gap is &#947; &#8722; u(k), not &#947;: the chain's &#916; = &#947; &#8722; u(n) + l (Eq. 24)");
        text_px(g, X(g, 0.0), py + M->H * sc + 78, 12, "start", "#a00",
                "places module n from module k's undisplaced origin, so u(k) shows up in the gap.");
    } else {
        text_px(g, X(g, 0.0), py + M->H * sc + 62, 12, "start", "#a00",
                "Pair 2 matches the reconstruction; pair 1 has the opposite slope (Eq. 15 adds x tan &#966;" SUB("1") "(n) while element 1");
        text_px(g, X(g, 0.0), py + M->H * sc + 78, 12, "start", "#a00",
                "rotating about A opens the gap by &#8722;x tan &#966;" SUB("1") "(n), as the SPC formula has it). At H = &#960;R pair 1 is 48 &#956;m long.");
    }
}

static int write_connectors_svg(const char *path)
{
    state2 *S = (state2 *)malloc(2 * sizeof(state2));
    svg g;
    double sc = 30.0, W = 1530.0, Hpx;
    int ok;
    if (!S) return 0;
    if (solve_pair(&S[0], MFT_CON_SPC, 0.5) != MFT_OK || solve_pair(&S[1], MFT_CON_TPC, 0.5) != MFT_OK) { free(S); return 0; }
    Hpx = 120 + S[0].M.H * sc + 170;
    if (!svg_open(&g, path, W, Hpx)) { free(S); return 0; }
    text_px(&g, W / 2, 26, 18, "middle", "black", "Circular-crease connectors between module k (upstream) and module n (downstream), as implemented");
    text_px(&g, W / 2, 48, 12, "middle", "#333",
            "H = 2&#960;R (visible H" SUB("1") "). Dashed: reference. Filled: the equilibrium at a prescribed axial end displacement of 0.5 mm, "
            "displacements exaggerated &#215;3 for the picture;");
    text_px(&g, W / 2, 64, 12, "middle", "#333",
            "all numbers are the unexaggerated values from mft_connector_elongations (Eq. 15) and from the gap between the reconstructed nodes (mft_global_nodes).");
    connector_panel(&g, &S[0], "SPC: single pair over [0, H]", 20, 130, sc);
    connector_panel(&g, &S[1], "TPC: two pairs over [0, H" SUB("1") "] and [0, H" SUB("2") "]", 760, 130, sc);
    {
        /* legend */
        double y = Hpx - 14, x = 40;
        fprintf(g.f, "<rect x=\"%.0f\" y=\"%.0f\" width=\"22\" height=\"12\" fill=\"%s\" fill-opacity=\"0.5\" stroke=\"%s\"/>\n", x, y - 10, COL_OPEN, COL_OPEN);
        text_px(&g, x + 28, y, 12, "start", "#222", "circular fold: SPC pair / TPC pair 1");
        x += 270;
        fprintf(g.f, "<rect x=\"%.0f\" y=\"%.0f\" width=\"22\" height=\"12\" fill=\"#ff7f0e\" fill-opacity=\"0.5\" stroke=\"#ff7f0e\"/>\n", x, y - 10);
        text_px(&g, x + 28, y, 12, "start", "#222", "TPC pair 2");
        x += 120;
        fprintf(g.f, "<rect x=\"%.0f\" y=\"%.0f\" width=\"22\" height=\"12\" fill=\"%s\" fill-opacity=\"0.4\" stroke=\"%s\"/>\n", x, y - 10, COL_CREASE, COL_CREASE);
        text_px(&g, x + 28, y, 12, "start", "#222", "helical BiPlan D-C-F-E (opens w0 &#8594; wa)");
        x += 300;
        fprintf(g.f, "<rect x=\"%.0f\" y=\"%.0f\" width=\"22\" height=\"12\" fill=\"none\" stroke=\"#888\" stroke-dasharray=\"4,3\"/>\n", x, y - 10);
        text_px(&g, x + 28, y, 12, "start", "#222", "reference state q = 0");
        x += 180;
        fprintf(g.f, "<circle cx=\"%.0f\" cy=\"%.0f\" r=\"6\" fill=\"white\" stroke=\"#000\" stroke-width=\"1.6\"/>\n", x + 8, y - 4);
        text_px(&g, x + 20, y, 12, "start", "#222", "pivots A (element 1) and G (element 2)");
    }
    ok = svg_close(&g);
    free(S);
    return ok;
}

int main(int argc, char **argv)
{
    const char *dir = argc > 1 ? argv[1] : "docs/figures";
    char path[1024];
    int rc = 0;
    if (argc > 2 || (argc == 2 && (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")))) {
        printf("usage: draw_module [DIR]   writes DIR/module.svg and DIR/connectors.svg (DIR defaults to docs/figures)\n");
        return argc > 2 ? 2 : 0;
    }
    snprintf(path, sizeof path, "%s/module.svg", dir);
    if (!write_module_svg(path)) { fprintf(stderr, "draw_module: cannot write '%s' (does the directory exist?)\n", path); rc = 1; }
    else printf("wrote %s\n", path);
    snprintf(path, sizeof path, "%s/connectors.svg", dir);
    if (!write_connectors_svg(path)) { fprintf(stderr, "draw_module: cannot write '%s' (does the directory exist?)\n", path); rc = 1; }
    else printf("wrote %s\n", path);
    return rc;
}
