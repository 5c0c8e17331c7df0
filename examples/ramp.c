/* ramp.c - the mft.h main demo: the Table S1 semi-bistable MFT under a
 * quasi-static axial force ramp.
 *
 *   cc -std=c99 -O2 -I. examples/ramp.c -o build/ramp -lm
 *   build/ramp [--steps N] [--force F] [--out DIR] [--help]
 *
 * Runs the default structure (zero mft_config = Table S1: N = 6 modules,
 * R = 2 mm, l = 3.6 mm, beta = 60 deg, H = pi*R, SPC,TPC,SPC,TPC,SPC) from
 * F = 0 to F (default 1.6 N, the terminal force of S9) in N steps (default
 * 32), prints one row per step and where the circular folds snap open next
 * to the snap force derived by hand from the fold law, and writes
 *   DIR/ramp.csv           the history (mft_history_write_csv)
 *   DIR/ramp_planar.svg    the deformed planar development at four loads
 *   DIR/ramp_cylinder.svg  the development wrapped on the cylinder (s -> s/R)
 *   DIR/ramp_curve.svg     force against axial end displacement
 * (DIR defaults to "out" and is created if missing).
 */
#if !defined(_WIN32) && !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L
#endif
#define MFT_IMPLEMENTATION
#include "mft.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _WIN32
#include <direct.h>
#define ramp_mkdir(p) _mkdir(p)
#else
#include <sys/stat.h>
#include <sys/types.h>
#define ramp_mkdir(p) mkdir((p), 0777)
#endif

#define PI 3.14159265358979323846
#define MAXBITS (2 * MFT_MAX_MODULES)

/* ---------------------------------------------------------------------
 * A very small SVG writer (pure C, only what the pictures need).
 * ------------------------------------------------------------------- */
typedef struct svg {
    FILE  *f;
    double ox, oy, sc; /* screen = (ox + sc*x, oy - sc*y): y up in model units */
} svg;

static int svg_open(svg *g, const char *path, double w, double h)
{
    g->f = fopen(path, "w");
    if (!g->f) return 0;
    g->ox = 0.0; g->oy = 0.0; g->sc = 1.0;
    fprintf(g->f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
                  "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" "
                  "viewBox=\"0 0 %.0f %.0f\" font-family=\"DejaVu Sans, Arial, sans-serif\">\n"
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
static double nz(double v) { return fabs(v) < 5e-4 ? 0.0 : v; } /* no "-0.000" */
static double sx(const svg *g, double x) { return g->ox + g->sc * x; }
static double sy(const svg *g, double y) { return g->oy - g->sc * y; }

/* polygon/polyline in model units; closed != 0 makes a polygon */
static void svg_path(svg *g, const double *xy, int n, int closed, const char *fill, const char *stroke,
                     double sw, double opacity, const char *dash)
{
    int i;
    fprintf(g->f, "<%s points=\"", closed ? "polygon" : "polyline");
    for (i = 0; i < n; ++i) fprintf(g->f, "%.2f,%.2f ", sx(g, xy[2 * i]), sy(g, xy[2 * i + 1]));
    fprintf(g->f, "\" fill=\"%s\" fill-opacity=\"%.2f\" stroke=\"%s\" stroke-width=\"%.2f\" stroke-linejoin=\"round\"%s%s%s/>\n",
            fill ? fill : "none", opacity, stroke ? stroke : "none", sw, dash ? " stroke-dasharray=\"" : "",
            dash ? dash : "", dash ? "\"" : "");
}
static void svg_line(svg *g, double x0, double y0, double x1, double y1, const char *stroke, double sw,
                     const char *dash)
{
    double p[4];
    p[0] = x0; p[1] = y0; p[2] = x1; p[3] = y1;
    svg_path(g, p, 2, 0, NULL, stroke, sw, 1.0, dash);
}
/* text at screen coordinates (pixels); anchor "start", "middle" or "end" */
static void svg_text_px(svg *g, double x, double y, double size, const char *anchor, const char *color,
                        const char *txt)
{
    fprintf(g->f, "<text x=\"%.1f\" y=\"%.1f\" font-size=\"%.1f\" text-anchor=\"%s\" fill=\"%s\">%s</text>\n", x, y,
            size, anchor, color, txt);
}
static void svg_text(svg *g, double x, double y, double size, const char *anchor, const char *color,
                     const char *txt)
{
    svg_text_px(g, sx(g, x), sy(g, y), size, anchor, color, txt);
}
static void svg_circle(svg *g, double x, double y, double r_px, const char *fill, const char *stroke)
{
    fprintf(g->f, "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"%.2f\" fill=\"%s\" stroke=\"%s\"/>\n", sx(g, x), sy(g, y), r_px,
            fill, stroke ? stroke : "none");
}
static void svg_rect_px(svg *g, double x, double y, double w, double h, const char *fill, const char *stroke,
                        double opacity)
{
    fprintf(g->f, "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"%s\" fill-opacity=\"%.2f\" stroke=\"%s\"/>\n",
            x, y, w, h, fill, opacity, stroke ? stroke : "none");
}

/* ---------------------------------------------------------------------
 * Fold states of a record, by the library's own classification.
 * ------------------------------------------------------------------- */
#define COL_EL1 "#c9d6e8"
#define COL_EL2 "#efd9b4"
#define COL_CLOSED "#1f5fbf"
#define COL_OPEN "#d62728"

/* bits[] in S11 order: helical N-1, circular N-2, ..., circular 0, helical 0 */
static int bit_helical(const mft_model *M, int m) { return 2 * (M->N - 1 - m); }
static int bit_circular(const mft_model *M, int j) { return 2 * (M->N - 2 - j) + 1; }

static int count_open_circular(const mft_model *M, const double *q)
{
    int bits[MAXBITS], j, n = 0;
    mft_fold_states(M, q, bits);
    for (j = 0; j + 1 < M->N; ++j) n += bits[bit_circular(M, j)] != 0;
    return n;
}

static const double *node(const mft_record *r, int m, int nd) { return r->nodes + (m * MFT_NODES + nd) * 2; }

/* Element polygons of module m in global coordinates: element 1 = A B C D,
 * element 2 = E F G. Returns the vertex count written to xy. */
static int element_poly(const mft_record *r, int m, int e, double *xy)
{
    static const int e1[4] = {MFT_NODE_A, MFT_NODE_B, MFT_NODE_C, MFT_NODE_D};
    static const int e2[3] = {MFT_NODE_E, MFT_NODE_F, MFT_NODE_G};
    const int *id = e == 1 ? e1 : e2;
    int n = e == 1 ? 4 : 3, i;
    for (i = 0; i < n; ++i) { xy[2 * i] = node(r, m, id[i])[0]; xy[2 * i + 1] = node(r, m, id[i])[1]; }
    return n;
}
/* Helical BiPlan strip of module m: D, C (element 1 side), F, E (element 2 side). */
static int helical_poly(const mft_record *r, int m, double *xy)
{
    static const int id[4] = {MFT_NODE_D, MFT_NODE_C, MFT_NODE_F, MFT_NODE_E};
    int i;
    for (i = 0; i < 4; ++i) { xy[2 * i] = node(r, m, id[i])[0]; xy[2 * i + 1] = node(r, m, id[i])[1]; }
    return 4;
}
/* Circular fold strip of interface j: face B-C(F) of module j and face
 * A-D/E-G of module j+1. */
static int circular_poly(const mft_record *r, int j, double *xy)
{
    const double *p[7];
    int i;
    p[0] = node(r, j, MFT_NODE_B); p[1] = node(r, j, MFT_NODE_C); p[2] = node(r, j, MFT_NODE_F);
    p[3] = node(r, j + 1, MFT_NODE_G); p[4] = node(r, j + 1, MFT_NODE_E); p[5] = node(r, j + 1, MFT_NODE_D);
    p[6] = node(r, j + 1, MFT_NODE_A);
    for (i = 0; i < 7; ++i) { xy[2 * i] = p[i][0]; xy[2 * i + 1] = p[i][1]; }
    return 7;
}

/* ---------------------------------------------------------------------
 * Picture 1: the deformed planar development.
 * ------------------------------------------------------------------- */
static void nice_ticks(double lo, double hi, double *t0, double *dt)
{
    double span = hi - lo, d = pow(10.0, floor(log10(span / 5.0)));
    if (span / d > 25.0) d *= 5.0;
    else if (span / d > 10.0) d *= 2.0;
    *dt = d;
    *t0 = ceil(lo / d - 1e-9) * d;
}

static int write_planar(const char *path, const mft_model *M, const mft_history *h, const int *sel, int nsel,
                        const char *const *tags)
{
    svg g;
    double zmin = 0.0, zmax = 0.0, smin = 0.0, smax = M->H, sc = 26.0, panel_h, W, Hpx, t0, dt, v;
    double left = 70.0, top = 70.0, gap = 62.0, xy[32];
    int k, m, i, j, bits[MAXBITS];
    char buf[256];
    for (k = 0; k < nsel; ++k) {
        const mft_record *r = &h->rec[sel[k]];
        for (i = 0; i < M->N * MFT_NODES; ++i) {
            double z = r->nodes[2 * i], s = r->nodes[2 * i + 1];
            if (z > zmax) zmax = z;
            if (z < zmin) zmin = z;
            if (s > smax) smax = s;
            if (s < smin) smin = s;
        }
    }
    zmin = floor(zmin) - 0.5; zmax = ceil(zmax) + 0.5; smin = floor(smin * 2.0) / 2.0 - 0.3; smax = smax + 0.3;
    panel_h = (smax - smin) * sc;
    W = left + (zmax - zmin) * sc + 40.0;
    Hpx = top + nsel * (panel_h + gap) + 30.0;
    if (!svg_open(&g, path, W, Hpx)) return 0;
    g.sc = sc;
    snprintf(buf, sizeof buf,
             "Planar development under the axial end force (Table S1 MFT, N = %d, H = &#960;R = %.3f mm)", M->N, M->H);
    svg_text_px(&g, W / 2, 24, 16, "middle", "black", buf);
    svg_text_px(&g, W / 2, 44, 12, "middle", "#444",
                "each module: element 1 = quadrilateral A-B-C-D, element 2 = triangle E-F-G; base clamped at z = 0; "
                "strips between elements are the folds");
    for (k = 0; k < nsel; ++k) {
        const mft_record *r = &h->rec[sel[k]];
        double ytop = top + k * (panel_h + gap);
        g.ox = left - zmin * sc;
        g.oy = ytop + panel_h + smin * sc;
        mft_fold_states(M, r->x, bits);
        /* frame and grid */
        svg_rect_px(&g, left, ytop, (zmax - zmin) * sc, panel_h, "#fafafa", "#999", 1.0);
        nice_ticks(zmin, zmax, &t0, &dt);
        for (v = t0; v <= zmax + 1e-9; v += dt) {
            svg_line(&g, v, smin, v, smax, "#e4e4e4", 0.6, NULL);
            snprintf(buf, sizeof buf, "%g", fabs(v) < 1e-9 ? 0.0 : v);
            svg_text_px(&g, sx(&g, v), ytop + panel_h + 14, 10, "middle", "#333", buf);
        }
        for (v = 0.0; v <= smax + 1e-9; v += 2.0) {
            svg_line(&g, zmin, v, zmax, v, "#e4e4e4", 0.6, NULL);
            snprintf(buf, sizeof buf, "%g", v);
            svg_text_px(&g, left - 5, sy(&g, v) + 4, 10, "end", "#333", buf);
        }
        svg_text_px(&g, left - 42, ytop + panel_h / 2 + 4, 11, "middle", "#333", "s [mm]");
        if (k == nsel - 1) svg_text_px(&g, left + (zmax - zmin) * sc / 2, ytop + panel_h + 30, 11, "middle", "#333", "z [mm] (axial)");
        /* clamped base */
        svg_line(&g, 0.0, 0.0, 0.0, M->H, "#333", 3.0, NULL);
        for (v = 0.2; v < M->H; v += 0.6) svg_line(&g, 0.0, v, -0.35, v - 0.35, "#333", 0.8, NULL);
        /* elements */
        for (m = 0; m < M->N; ++m) {
            int n = element_poly(r, m, 1, xy);
            svg_path(&g, xy, n, 1, COL_EL1, "#4a5a70", 0.8, 1.0, NULL);
            n = element_poly(r, m, 2, xy);
            svg_path(&g, xy, n, 1, COL_EL2, "#7a6030", 0.8, 1.0, NULL);
        }
        /* folds on top, coloured by state */
        for (m = 0; m < M->N; ++m) {
            int open = bits[bit_helical(M, m)], n = helical_poly(r, m, xy);
            svg_path(&g, xy, n, 1, open ? COL_OPEN : COL_CLOSED, open ? COL_OPEN : COL_CLOSED, 1.6, 0.45, NULL);
        }
        for (j = 0; j + 1 < M->N; ++j) {
            int open = bits[bit_circular(M, j)], n = circular_poly(r, j, xy);
            svg_path(&g, xy, n, 1, open ? COL_OPEN : COL_CLOSED, open ? COL_OPEN : COL_CLOSED, 1.6, 0.40, NULL);
            /* connector type label at mid-height of the fold */
            svg_text(&g, 0.5 * (node(r, j, MFT_NODE_B)[0] + node(r, j + 1, MFT_NODE_A)[0]), M->H * 0.5 - 0.2, 9,
                     "middle", "#222", M->con[j] == MFT_CON_SPC ? "SPC" : "TPC");
        }
        /* end point */
        {
            double P[2], e0;
            const double *B = node(r, M->N - 1, MFT_NODE_B), *C = node(r, M->N - 1, MFT_NODE_C);
            e0 = M->end_s / M->H;
            P[0] = B[0] + e0 * (C[0] - B[0]);
            P[1] = B[1] + e0 * (C[1] - B[1]);
            svg_circle(&g, P[0], P[1], 4.0, "black", NULL);
            svg_text(&g, P[0] + 0.25, P[1] + 0.15, 10, "start", "black", "P");
        }
        {
            char lab[MAXBITS / 4 + 2];
            int nb = mft_fold_states(M, r->x, bits);
            mft_state_label(bits, nb, lab);
            snprintf(buf, sizeof buf,
                     "F = %.3f N %s: end uz = %.3f mm, us = %.3f mm, slope = %.4f rad, state %s, %d of %d circular folds open",
                     r->load.Fz, tags[k], nz(r->end.uz), nz(r->end.us), nz(r->end.theta), lab, count_open_circular(M, r->x), M->N - 1);
            svg_text_px(&g, left, ytop - 7, 12, "start", "black", buf);
        }
    }
    /* legend */
    {
        double y = Hpx - 14, x = left;
        svg_rect_px(&g, x, y - 10, 22, 12, COL_EL1, "#4a5a70", 1.0);
        svg_text_px(&g, x + 28, y, 11, "start", "#222", "element 1 (A-B-C-D)");
        x += 150;
        svg_rect_px(&g, x, y - 10, 22, 12, COL_EL2, "#7a6030", 1.0);
        svg_text_px(&g, x + 28, y, 11, "start", "#222", "element 2 (E-F-G)");
        x += 140;
        svg_rect_px(&g, x, y - 10, 22, 12, COL_CLOSED, COL_CLOSED, 0.6);
        svg_text_px(&g, x + 28, y, 11, "start", "#222", "fold closed");
        x += 100;
        svg_rect_px(&g, x, y - 10, 22, 12, COL_OPEN, COL_OPEN, 0.6);
        svg_text_px(&g, x + 28, y, 11, "start", "#222", "fold open (open phase over most of its length)");
        x += 290;
        fprintf(g.f, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"4\" fill=\"black\"/>\n", x + 8, y - 4);
        svg_text_px(&g, x + 18, y, 11, "start", "#222", "end point P (mid face B-C)");
    }
    return svg_close(&g);
}

/* ---------------------------------------------------------------------
 * Picture 2: the development wrapped on the cylinder of radius R:
 * (z, s) -> (z, R cos(s/R), R sin(s/R)), oblique projection, painter's
 * algorithm on small patches so that hidden parts are covered.
 * ------------------------------------------------------------------- */
typedef struct patch {
    double depth;
    int    n;            /* vertices (screen units); n == 2: an edge segment */
    double xy[2 * 12];
    char   fill[8];
    char   stroke[8];
    double sw, op;
} patch;

typedef struct scene {
    patch *p;
    int    n, cap;
    double R, ca, sa, k; /* oblique projection: depth axis drawn at angle a, scaled k */
} scene;

static void wrap3(const scene *S, double z, double s, double out[3])
{
    double th = s / S->R;
    out[0] = z;
    out[1] = S->R * cos(th); /* towards the viewer */
    out[2] = S->R * sin(th); /* up */
}
static void project(const scene *S, const double p[3], double *u, double *v)
{
    /* orthographic camera: turn about the vertical by the yaw (ca, sa), then
     * tilt down by the pitch (k = its angle) */
    double x1 = p[0] * S->ca - p[1] * S->sa, y1 = p[0] * S->sa + p[1] * S->ca;
    *u = x1;
    *v = -y1 * sin(S->k) + p[2] * cos(S->k);
}
static double view_depth(const scene *S, const double p[3])
{
    double y1 = p[0] * S->sa + p[1] * S->ca;
    return y1 * cos(S->k) + p[2] * sin(S->k); /* towards the viewer */
}
static patch *scene_add(scene *S)
{
    if (S->n == S->cap) {
        int nc = S->cap ? 2 * S->cap : 1024;
        patch *np = (patch *)realloc(S->p, sizeof(patch) * (size_t)nc);
        if (!np) return NULL;
        S->p = np; S->cap = nc;
    }
    memset(&S->p[S->n], 0, sizeof(patch));
    return &S->p[S->n++];
}

static void shade(const char *base_hex, double nz_view, char *out)
{
    unsigned r, g, b;
    double f = 0.55 + 0.45 * nz_view;
    sscanf(base_hex + 1, "%02x%02x%02x", &r, &g, &b);
    if (f > 1.0) f = 1.0;
    if (f < 0.3) f = 0.3;
    sprintf(out, "#%02x%02x%02x", (unsigned)(r * f), (unsigned)(g * f), (unsigned)(b * f));
}

/* Clip a convex polygon (planar coordinates) to s in [s0, s1]. */
static int clip_band(const double *in, int n, double s0, double s1, double *out)
{
    double tmp[64];
    int pass, i, m, cnt = n;
    const double *src = in;
    double *dst = tmp;
    for (pass = 0; pass < 2; ++pass) {
        m = 0;
        for (i = 0; i < cnt; ++i) {
            const double *a = src + 2 * i, *b = src + 2 * ((i + 1) % cnt);
            double da = pass == 0 ? a[1] - s0 : s1 - a[1], db = pass == 0 ? b[1] - s0 : s1 - b[1];
            if (da >= 0.0) { dst[2 * m] = a[0]; dst[2 * m + 1] = a[1]; ++m; }
            if ((da >= 0.0) != (db >= 0.0) && m < 15) {
                double t = da / (da - db);
                dst[2 * m] = a[0] + t * (b[0] - a[0]);
                dst[2 * m + 1] = a[1] + t * (b[1] - a[1]);
                ++m;
            }
        }
        cnt = m;
        src = dst;
        dst = out;
    }
    return cnt;
}

/* Add a planar polygon as wrapped patches (bands of height ds). */
static void scene_poly(scene *S, const double *xy, int n, const char *fill, double op, double ds, double smin, double smax)
{
    double s0, band[32];
    for (s0 = smin; s0 < smax; s0 += ds) {
        int nb = clip_band(xy, n, s0, s0 + ds, band), i;
        double dsum = 0.0, sm = 0.0, p3[3];
        patch *P;
        if (nb < 3 || nb > 12) continue;
        P = scene_add(S);
        if (!P) return;
        P->n = nb;
        for (i = 0; i < nb; ++i) {
            wrap3(S, band[2 * i], band[2 * i + 1], p3);
            project(S, p3, &P->xy[2 * i], &P->xy[2 * i + 1]);
            dsum += view_depth(S, p3);
            sm += band[2 * i + 1];
        }
        P->depth = dsum / nb;
        sm /= nb;
        /* the outward normal is (0, cos, sin); light from the viewer, slightly above */
        {
            double n3[3], o3[3], c3[3];
            /* outward normal (0, cos, sin) seen by the camera; light from the viewer, above */
            o3[0] = 0.0; o3[1] = 0.0; o3[2] = 0.0;
            n3[0] = 0.0; n3[1] = cos(sm / S->R); n3[2] = sin(sm / S->R);
            c3[0] = n3[0]; c3[1] = n3[1]; c3[2] = n3[2];
            shade(fill, 0.7 * (view_depth(S, c3) - view_depth(S, o3)) + 0.5 * n3[2], P->fill);
        }
        strcpy(P->stroke, P->fill);
        P->sw = 0.9;
        P->op = op;
    }
}
/* Add a planar segment as wrapped edge pieces. */
static void scene_edge(scene *S, const double *a, const double *b, const char *col, double sw, int pieces)
{
    int i;
    for (i = 0; i < pieces; ++i) {
        double t0 = (double)i / pieces, t1 = (double)(i + 1) / pieces, p0[3], p1[3];
        patch *P = scene_add(S);
        if (!P) return;
        wrap3(S, a[0] + t0 * (b[0] - a[0]), a[1] + t0 * (b[1] - a[1]), p0);
        wrap3(S, a[0] + t1 * (b[0] - a[0]), a[1] + t1 * (b[1] - a[1]), p1);
        P->n = 2;
        project(S, p0, &P->xy[0], &P->xy[1]);
        project(S, p1, &P->xy[2], &P->xy[3]);
        P->depth = 0.5 * (view_depth(S, p0) + view_depth(S, p1)) + 1.0; /* in front of its surface (patch depths vary by ~0.8 mm along z) */
        strcpy(P->stroke, col);
        P->sw = sw;
        P->op = 1.0;
    }
}
static int patch_cmp(const void *a, const void *b)
{
    double da = ((const patch *)a)->depth, db = ((const patch *)b)->depth;
    return da < db ? -1 : da > db ? 1 : 0;
}

static void scene_record(scene *S, const mft_model *M, const mft_record *r)
{
    int m, j, e, i, bits[MAXBITS];
    double xy[32];
    double ds = M->H / 48.0;
    mft_fold_states(M, r->x, bits);
    for (m = 0; m < M->N; ++m)
        for (e = 1; e <= 2; ++e) {
            int n = element_poly(r, m, e, xy);
            scene_poly(S, xy, n, e == 1 ? COL_EL1 : COL_EL2, 1.0, ds, -2.0, M->H + 2.0);
            for (i = 0; i < n; ++i) scene_edge(S, xy + 2 * i, xy + 2 * ((i + 1) % n), "#333333", 0.7, 12);
        }
    for (j = 0; j + 1 < M->N; ++j) {
        int open = bits[bit_circular(M, j)];
        /* the circular fold strip (convex enough for band clipping: B C G A) */
        double q4[8];
        circular_poly(r, j, xy);
        q4[0] = xy[0]; q4[1] = xy[1]; q4[2] = xy[2]; q4[3] = xy[3];
        q4[4] = xy[6]; q4[5] = xy[7]; q4[6] = xy[12]; q4[7] = xy[13];
        scene_poly(S, q4, 4, open ? COL_OPEN : COL_CLOSED, 1.0, ds, -2.0, M->H + 2.0);
        scene_edge(S, xy + 0, xy + 2, open ? COL_OPEN : COL_CLOSED, 1.6, 16);
        scene_edge(S, xy + 12, xy + 6, open ? COL_OPEN : COL_CLOSED, 1.6, 16);
    }
    for (m = 0; m < M->N; ++m) {
        int open = bits[bit_helical(M, m)];
        helical_poly(r, m, xy);
        scene_edge(S, xy + 0, xy + 2, open ? COL_OPEN : COL_CLOSED, 1.8, 16);
    }
    /* the clamped base edge A-G of module 0 */
    scene_edge(S, node(r, 0, MFT_NODE_A), node(r, 0, MFT_NODE_G), "#000000", 2.6, 16);
}

static int write_cylinder(const char *path, const mft_model *M, const mft_history *h, const int *sel, int nsel,
                          const char *const *tags)
{
    svg g;
    scene S;
    double umin = 1e30, umax = -1e30, vmin = 1e30, vmax = -1e30, sc = 24.0, W, Hpx, top = 64.0, gap = 48.0, left = 30.0;
    double panel_h;
    int k, i, ok;
    char buf[256];
    memset(&S, 0, sizeof S);
    S.R = M->R; S.ca = cos(-12.0 * PI / 180.0); S.sa = sin(-12.0 * PI / 180.0); S.k = 28.0 * PI / 180.0;
    /* extent over all selected records */
    for (k = 0; k < nsel; ++k) {
        S.n = 0;
        scene_record(&S, M, &h->rec[sel[k]]);
        for (i = 0; i < S.n; ++i) {
            int v;
            for (v = 0; v < S.p[i].n; ++v) {
                double u = S.p[i].xy[2 * v], w = S.p[i].xy[2 * v + 1];
                if (u < umin) umin = u;
                if (u > umax) umax = u;
                if (w < vmin) vmin = w;
                if (w > vmax) vmax = w;
            }
        }
    }
    umin -= 1.0; umax += 1.0; vmin -= 1.4; vmax += 0.4;
    panel_h = (vmax - vmin) * sc;
    W = left + (umax - umin) * sc + 30.0;
    if (W < 940.0) W = 940.0;
    Hpx = top + nsel * (panel_h + gap) + 40.0;
    if (!svg_open(&g, path, W, Hpx)) { free(S.p); return 0; }
    g.sc = sc;
    snprintf(buf, sizeof buf, "Reconstructed cylindrical response: the development wrapped on the tube, s &#8594; angle s/R (R = %.2f mm)", M->R);
    svg_text_px(&g, W / 2, 22, 16, "middle", "black", buf);
    snprintf(buf, sizeof buf,
             "H = &#960;R = %.3f mm: the development is half the circumference (the symmetric other half is not drawn); orthographic view",
             M->H);
    svg_text_px(&g, W / 2, 42, 12, "middle", "#444", buf);
    for (k = 0; k < nsel; ++k) {
        const mft_record *r = &h->rec[sel[k]];
        double ytop = top + k * (panel_h + gap), a0[3], a1[3], u0, v0, u1, v1;
        char lab[MAXBITS / 4 + 2];
        int bits[MAXBITS], nb;
        g.ox = left - umin * sc;
        g.oy = ytop + panel_h + vmin * sc;
        S.n = 0;
        scene_record(&S, M, r);
        qsort(S.p, (size_t)S.n, sizeof(patch), patch_cmp);
        /* tube axis (dash-dot) and the clamped base ring, drawn first */
        a0[0] = -0.5; a0[1] = 0; a0[2] = 0;
        a1[0] = r->nodes[((M->N - 1) * MFT_NODES + MFT_NODE_B) * 2] + 1.0; a1[1] = 0; a1[2] = 0;
        project(&S, a0, &u0, &v0);
        project(&S, a1, &u1, &v1);
        svg_line(&g, u0, v0, u1, v1, "#888", 0.8, "6,3,1,3");
        for (i = 0; i < S.n; ++i) {
            const patch *P = &S.p[i];
            if (P->n == 2) svg_path(&g, P->xy, 2, 0, NULL, P->stroke, P->sw, 1.0, NULL);
            else svg_path(&g, P->xy, P->n, 1, P->fill, P->stroke, P->sw, P->op, NULL);
        }
        {
            /* end point P on the last module's face B-C */
            const double *B = node(r, M->N - 1, MFT_NODE_B), *C = node(r, M->N - 1, MFT_NODE_C);
            double e0 = M->end_s / M->H, p3[3], pu, pv;
            wrap3(&S, B[0] + e0 * (C[0] - B[0]), B[1] + e0 * (C[1] - B[1]), p3);
            project(&S, p3, &pu, &pv);
            svg_circle(&g, pu, pv, 4.0, "black", "white");
            svg_text(&g, pu + 0.3, pv + 0.2, 11, "start", "black", "P");
        }
        nb = mft_fold_states(M, r->x, bits);
        mft_state_label(bits, nb, lab);
        snprintf(buf, sizeof buf, "F = %.3f N %s: end uz = %.3f mm, state %s (%d of %d circular folds open)", r->load.Fz,
                 tags[k], nz(r->end.uz), lab, count_open_circular(M, r->x), M->N - 1);
        svg_text_px(&g, left, ytop + 4, 12, "start", "black", buf);
        /* scale bar: 5 mm along the tube axis, as projected */
        svg_line(&g, umin + 0.5, vmin + 0.3, umin + 0.5 + 5.0 * S.ca, vmin + 0.3, "black", 1.5, NULL);
        svg_text(&g, umin + 0.5 + 2.5 * S.ca, vmin + 0.5, 10, "middle", "black", "5 mm along the axis");
    }
    {
        double y = Hpx - 16, x = left;
        svg_rect_px(&g, x, y - 10, 22, 12, COL_EL1, "#4a5a70", 1.0);
        svg_text_px(&g, x + 28, y, 11, "start", "#222", "element 1");
        x += 100;
        svg_rect_px(&g, x, y - 10, 22, 12, COL_EL2, "#7a6030", 1.0);
        svg_text_px(&g, x + 28, y, 11, "start", "#222", "element 2");
        x += 100;
        svg_rect_px(&g, x, y - 10, 22, 12, COL_CLOSED, COL_CLOSED, 0.8);
        svg_text_px(&g, x + 28, y, 11, "start", "#222", "fold closed (helical crease line / circular fold ring)");
        x += 330;
        svg_rect_px(&g, x, y - 10, 22, 12, COL_OPEN, COL_OPEN, 0.8);
        svg_text_px(&g, x + 28, y, 11, "start", "#222", "fold open");
    }
    ok = svg_close(&g);
    free(S.p);
    return ok;
}

/* ---------------------------------------------------------------------
 * Picture 3: force against axial end displacement.
 * ------------------------------------------------------------------- */
static int write_curve(const char *path, const mft_model *M, const mft_history *h, int snap, int snap_end,
                       double F_hand)
{
    svg g;
    double W = 640, Hp = 440, L = 70, T = 50, PW = 520, PH = 320, umax = 0.0, fmax = 0.0, t0, dt, v;
    int i;
    char buf[200];
    for (i = 0; i < h->count; ++i) {
        if (h->rec[i].end.uz > umax) umax = h->rec[i].end.uz;
        if (h->rec[i].load.Fz > fmax) fmax = h->rec[i].load.Fz;
    }
    if (F_hand > fmax) fmax = F_hand;
    umax = umax > 0.0 ? umax * 1.08 : 1.0;
    fmax = fmax > 0.0 ? fmax * 1.1 : 1.0;
    if (!svg_open(&g, path, W, Hp)) return 0;
    g.ox = L; g.oy = T + PH;
    /* non-uniform axes: x in mm, y in N, mapped separately */
#define CX(u) (L + PW * (u) / umax)
#define CY(f) (T + PH - PH * (f) / fmax)
    svg_text_px(&g, W / 2, 24, 15, "middle", "black", "Force-controlled ramp: end force against axial end displacement");
    svg_rect_px(&g, L, T, PW, PH, "#fcfcfc", "#888", 1.0);
    nice_ticks(0.0, umax, &t0, &dt);
    for (v = t0; v <= umax + 1e-9; v += dt) {
        fprintf(g.f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#e4e4e4\"/>\n", CX(v), (double)T, CX(v), T + PH);
        snprintf(buf, sizeof buf, "%g", nz(v));
        svg_text_px(&g, CX(v), T + PH + 16, 11, "middle", "#333", buf);
    }
    nice_ticks(0.0, fmax, &t0, &dt);
    for (v = t0; v <= fmax + 1e-9; v += dt) {
        fprintf(g.f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#e4e4e4\"/>\n", (double)L, CY(v), L + PW, CY(v));
        snprintf(buf, sizeof buf, "%g", nz(v));
        svg_text_px(&g, L - 6, CY(v) + 4, 11, "end", "#333", buf);
    }
    svg_text_px(&g, L + PW / 2, T + PH + 36, 12, "middle", "#222", "axial end displacement uz [mm]");
    fprintf(g.f, "<text x=\"20\" y=\"%.1f\" font-size=\"12\" text-anchor=\"middle\" fill=\"#222\" transform=\"rotate(-90 20 %.1f)\">end force F [N]</text>\n",
            T + PH / 2, T + PH / 2);
    /* hand-derived snap force */
    fprintf(g.f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#2a9d2a\" stroke-width=\"1.2\" stroke-dasharray=\"6,4\"/>\n",
            (double)L, CY(F_hand), L + PW, CY(F_hand));
    snprintf(buf, sizeof buf, "hand-derived snap force f(l1)&#183;H = %.3f N", F_hand);
    svg_text_px(&g, L + PW - 6, CY(F_hand) + 16, 11, "end", "#2a7d2a", buf);
    /* the curve: closed branch (blue), the snap (dashed: records snap-1 ..
     * snap_end are joined by jumps, not by equilibrium paths), open branch (red) */
    {
        int seg, lo, hi;
        for (seg = 0; seg < 3; ++seg) {
            if (snap <= 0) { if (seg) break; lo = 0; hi = h->count - 1; }
            else if (seg == 0) { lo = 0; hi = snap - 1; }
            else if (seg == 1) { lo = snap - 1; hi = snap_end; }
            else { lo = snap_end; hi = h->count - 1; }
            fprintf(g.f, "<polyline points=\"");
            for (i = lo; i <= hi; ++i) fprintf(g.f, "%.1f,%.1f ", CX(h->rec[i].end.uz), CY(h->rec[i].load.Fz));
            fprintf(g.f, "\" fill=\"none\" stroke=\"%s\" stroke-width=\"%s\"%s/>\n", seg == 0 ? "#1f5fbf" : "#d62728",
                    seg == 1 ? "1.5" : "2", seg == 1 ? " stroke-dasharray=\"5,4\"" : "");
        }
    }
    for (i = 0; i < h->count; ++i) {
        int open = count_open_circular(M, h->rec[i].x) > 0;
        fprintf(g.f, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"2.6\" fill=\"%s\"/>\n", CX(h->rec[i].end.uz), CY(h->rec[i].load.Fz),
                open ? "#d62728" : "#1f5fbf");
    }
    if (snap > 0) {
        const mft_record *a = &h->rec[snap - 1], *b = &h->rec[snap_end];
        double xm = 0.5 * (CX(a->end.uz) + CX(b->end.uz));
        snprintf(buf, sizeof buf, "snap: circular folds open %d &#8594; %d of %d between F = %.3f and %.3f N",
                 count_open_circular(M, a->x), count_open_circular(M, b->x), M->N - 1, a->load.Fz, b->load.Fz);
        svg_text_px(&g, xm, CY(b->load.Fz) - 30, 11, "middle", "#b01010", buf);
        snprintf(buf, sizeof buf, "(uz jumps %.3f &#8594; %.3f mm)", a->end.uz, b->end.uz);
        svg_text_px(&g, xm, CY(b->load.Fz) - 16, 11, "middle", "#b01010", buf);
    }
    fprintf(g.f, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"3\" fill=\"#1f5fbf\"/>\n", L + 16.0, Hp - 14.0);
    svg_text_px(&g, L + 24, Hp - 10, 11, "start", "#222", "all circular folds closed");
    fprintf(g.f, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"3\" fill=\"#d62728\"/>\n", L + 210.0, Hp - 14.0);
    svg_text_px(&g, L + 218, Hp - 10, 11, "start", "#222", "circular folds open (one point per load step)");
#undef CX
#undef CY
    return svg_close(&g);
}

/* ---------------------------------------------------------------------
 * Driver.
 * ------------------------------------------------------------------- */
static void usage(FILE *f)
{
    fprintf(f,
            "usage: ramp [--steps N] [--force F] [--out DIR] [--help]\n"
            "  Quasi-static axial force ramp 0 -> F on the Table S1 semi-bistable MFT\n"
            "  (6 modules, H = pi*R, connectors SPC,TPC,SPC,TPC,SPC).\n"
            "  --steps N   load steps after the reference state (default 32, 1..4000)\n"
            "  --force F   terminal axial end force in N (default 1.6, the S9 value)\n"
            "  --out DIR   output directory, created if missing (default out)\n"
            "  writes DIR/ramp.csv, DIR/ramp_planar.svg, DIR/ramp_cylinder.svg, DIR/ramp_curve.svg\n");
}

/* mkdir -p: create dir and any missing parents. */
static int ensure_dir(const char *dir)
{
    char buf[1024];
    struct stat st;
    size_t i, n = strlen(dir);
    if (n == 0 || n >= sizeof buf) { fprintf(stderr, "ramp: output directory name too long or empty\n"); return 0; }
    memcpy(buf, dir, n + 1);
    for (i = 1; i <= n; ++i) {
        if (buf[i] != '/' && buf[i] != 0) continue;
        buf[i] = 0;
        if (stat(buf, &st) != 0) {
            if (ramp_mkdir(buf) != 0) {
                fprintf(stderr, "ramp: cannot create output directory '%s': %s\n", buf, strerror(errno));
                return 0;
            }
        } else if (!S_ISDIR(st.st_mode)) {
            fprintf(stderr, "ramp: output path '%s' exists and is not a directory\n", buf);
            return 0;
        }
        if (i < n) buf[i] = '/';
    }
    return 1;
}

static void progress(void *user, int step, int nsteps)
{
    int *every = (int *)user;
    if (step % *every == 0 || step == nsteps) {
        printf("%s%d", step == *every ? "" : " ", step);
        fflush(stdout);
    }
}

int main(int argc, char **argv)
{
    mft_config cfg;
    mft_model M;
    mft_history h;
    mft_qs_opts o;
    char msg[256], path[1024], lab[MAXBITS / 4 + 2];
    const char *out = "out";
    double Fend = 1.6, F_hand, gam_hand, gam_mean = 0.0;
    int steps = 32, i, st, snap = -1, snap_end = -1, every, bits[MAXBITS], nb, j, rc = 0;
    int sel[4], nsel = 0;
    const char *tags[4];

    for (i = 1; i < argc; ++i) {
        char *end = NULL;
        const char *opt = argv[i];
        if (!strcmp(opt, "--help") || !strcmp(opt, "-h")) { usage(stdout); return 0; }
        if (strcmp(opt, "--steps") && strcmp(opt, "--force") && strcmp(opt, "--out")) {
            fprintf(stderr, "ramp: unknown option '%s' (see --help)\n", opt);
            return 2;
        }
        if (i + 1 >= argc) { fprintf(stderr, "ramp: option '%s' needs a value (see --help)\n", opt); return 2; }
        ++i;
        if (!strcmp(opt, "--steps")) {
            long v = strtol(argv[i], &end, 10);
            if (end == argv[i] || *end || v < 1 || v > 4000) {
                fprintf(stderr, "ramp: --steps must be an integer in 1..4000, got '%s'\n", argv[i]);
                return 2;
            }
            steps = (int)v;
        } else if (!strcmp(opt, "--force")) {
            Fend = strtod(argv[i], &end);
            if (end == argv[i] || *end || !(Fend > 0.0 && Fend < 1e3)) {
                fprintf(stderr, "ramp: --force must be a number in (0, 1000) N, got '%s'\n", argv[i]);
                return 2;
            }
        } else {
            out = argv[i];
            if (!*out) { fprintf(stderr, "ramp: --out needs a directory name\n"); return 2; }
        }
    }

    memset(&cfg, 0, sizeof cfg); /* zero config = Table S1 semi-bistable MFT */
    st = mft_model_init(&M, &cfg, msg, sizeof msg);
    if (st != MFT_OK) { fprintf(stderr, "ramp: model: %s (%s)\n", mft_result_string(st), msg); return 1; }
    if (!ensure_dir(out)) return 1;

    printf("mft.h %s - Table S1 semi-bistable MFT: N = %d, R = %g mm, l = %g mm, beta = %g deg\n", mft_version(), M.N, M.R,
           M.l, M.beta * 180.0 / PI);
    printf("  H = pi*R = %.4f mm (H1 = %.4f, H2 = %.4f mm), connectors", M.H, M.H1, M.H2);
    for (j = 0; j + 1 < M.N; ++j) printf(" %s", M.con[j] == MFT_CON_SPC ? "SPC" : "TPC");
    printf("\n  circular fold law k = [%g, %g, %g] N/mm^2, breakpoints [%g, %g] mm; helical k = %g N/mm^2\n",
           M.circ[0].k[0], M.circ[0].k[1], M.circ[0].k[2], M.circ[0].brk[0], M.circ[0].brk[1], M.helic[0].k[0]);

    st = mft_history_alloc(&h, &M, MFT_CONTROL_FORCE, steps + 1);
    if (st != MFT_OK) { fprintf(stderr, "ramp: history: %s\n", mft_result_string(st)); return 1; }
    memset(&o, 0, sizeof o);
    o.nsteps = steps;
    o.load_end.control = MFT_CONTROL_FORCE;
    o.load_end.Fz = Fend;
    o.newton = mft_newton_opts_default();
    o.stability = 1;
    every = steps <= 40 ? 1 : steps / 20;
    o.progress = progress;
    o.user = &every;
    printf("ramp F = 0 -> %g N in %d steps; step:", Fend, steps);
    fflush(stdout);
    st = mft_quasistatic(&M, &o, &h);
    printf("\n");
    if (st != MFT_OK)
        fprintf(stderr, "ramp: warning: step %d did not converge (%s); keeping the %d converged records\n", h.failed_step,
                mft_result_string(st), h.count);
    if (h.count < 1) { mft_history_free(&h); return 1; }

    /* the snap: first step where a circular fold is open and was not before */
    for (i = 1; i < h.count; ++i)
        if (count_open_circular(&M, h.rec[i].x) > count_open_circular(&M, h.rec[i - 1].x)) { snap = i; break; }
    /* with fine steps the folds open one after another: the snap ends at the
     * last step of that run of openings */
    if (snap > 0)
        for (snap_end = snap; snap_end + 1 < h.count; ++snap_end)
            if (count_open_circular(&M, h.rec[snap_end + 1].x) <= count_open_circular(&M, h.rec[snap_end].x)) break;

    printf("\n step   F [N]   uz [mm]   us [mm]  slope [rad]  state  folds(free end->base)  open circ  stable  iter\n");
    {
        int show_every = h.count <= 41 ? 1 : (h.count + 39) / 40;
        for (i = 0; i < h.count; ++i) {
            const mft_record *r = &h.rec[i];
            char bs[MAXBITS + 1];
            int b;
            if (i % show_every && i != h.count - 1 && !(snap > 0 && i >= snap - 1 && i <= snap_end)) continue;
            nb = mft_fold_states(&M, r->x, bits);
            mft_state_label(bits, nb, lab);
            for (b = 0; b < nb; ++b) bs[b] = bits[b] ? '1' : '0';
            bs[nb] = 0;
            printf("%5d %7.4f %9.4f %9.4f %11.5f  %5s  %-21s  %5d/%d  %6s  %4d%s%s\n", i, r->load.Fz, r->end.uz, r->end.us,
                   r->end.theta, lab, bs, count_open_circular(&M, r->x), M.N - 1,
                   r->stable < 0 ? "?" : r->stable ? "yes" : "NO", r->iterations, r->relaxed ? " relaxed" : "",
                   i == snap ? "  <- snap" : snap > 0 && i > snap && i <= snap_end ? "  <- snap (cont.)" : "");
        }
    }

    /* hand derivation: under an axial end force every connector strip carries
     * a uniform opening gamma with F = f(gamma) * H (SPC: one pair of length
     * H; TPC: pairs of length H1 + H2 = H). The closed branch ends at the
     * first breakpoint l1, so the snap force is f(l1) * H; on the open branch
     * gamma = l2 + (F/H - f(l2)) / k3. */
    {
        const mft_law *c = &M.circ[0];
        double fl1 = mft_law_force(c, c->brk[0]);
        F_hand = fl1 * M.H;
        gam_hand = c->brk[1] + (Fend / M.H - c->fb[1]) / c->k[2];
        for (j = 0; j + 1 < M.N; ++j) gam_mean += h.rec[h.count - 1].x[3 * M.N + j];
        gam_mean /= M.N - 1;
        printf("\nsummary\n");
        if (snap > 0) {
            printf("  snap: the circular folds open between step %d (F = %.4f N) and step %d (F = %.4f N),\n"
                   "        end uz jumps %.4f -> %.4f mm\n",
                   snap - 1, h.rec[snap - 1].load.Fz, snap, h.rec[snap].load.Fz, h.rec[snap - 1].end.uz, h.rec[snap_end].end.uz);
            if (snap_end > snap)
                printf("        (the openings continue to step %d, F = %.4f N: %d of %d open)\n", snap_end,
                       h.rec[snap_end].load.Fz, count_open_circular(&M, h.rec[snap_end].x), M.N - 1);
        } else
            printf("  snap: none - no circular fold opened up to F = %.4f N\n", h.rec[h.count - 1].load.Fz);
        printf("  hand-derived snap force f(l1)*H = %.3g N/mm * %.4f mm = %.4f N  (%s)\n", fl1, M.H, F_hand,
               snap > 0 ? (F_hand > h.rec[snap - 1].load.Fz && F_hand <= h.rec[snap].load.Fz ? "inside the bracket"
                                                                                             : "OUTSIDE the bracket")
                        : (F_hand > h.rec[h.count - 1].load.Fz ? "above the ramp's end" : "reached but no snap"));
        if (h.status == MFT_OK && snap > 0)
            printf("  open-branch gamma at F = %g N: mean of the model %.4f mm, hand l2 + (F/H - f(l2))/k3 = %.4f mm\n", Fend,
                   gam_mean, gam_hand);
        printf("  final end: uz = %.4f mm, us = %.4f mm, slope = %.5f rad\n", h.rec[h.count - 1].end.uz,
               h.rec[h.count - 1].end.us, h.rec[h.count - 1].end.theta);
    }

    /* outputs */
    snprintf(path, sizeof path, "%s/ramp.csv", out);
    st = mft_history_write_csv(&M, &h, path);
    if (st != MFT_OK) { fprintf(stderr, "ramp: cannot write '%s': %s\n", path, strerror(errno)); rc = 1; }
    else printf("wrote %s\n", path);

    /* load levels for the pictures: unloaded, mid-way, just before and just
     * after the snap, and the end of the ramp (four of them) */
    sel[nsel] = 0; tags[nsel++] = "(reference)";
    if (snap > 0) {
        if (snap - 1 > 0) { sel[nsel] = snap - 1; tags[nsel++] = "(last step before the snap)"; }
        sel[nsel] = snap_end; tags[nsel++] = "(first step after the snap)";
        if (h.count - 1 > snap_end) { sel[nsel] = h.count - 1; tags[nsel++] = "(end of the ramp)"; }
    } else {
        if (h.count > 2) { sel[nsel] = (h.count - 1) / 2; tags[nsel++] = "(mid-ramp)"; }
        if (h.count > 1) { sel[nsel] = h.count - 1; tags[nsel++] = "(end of the ramp)"; }
    }
    snprintf(path, sizeof path, "%s/ramp_planar.svg", out);
    if (!write_planar(path, &M, &h, sel, nsel, tags)) { fprintf(stderr, "ramp: cannot write '%s'\n", path); rc = 1; }
    else printf("wrote %s\n", path);
    {
        /* the cylinder shows three states: reference, before and after the snap */
        int cs[3], nc = 0;
        const char *ct[3];
        cs[nc] = sel[0]; ct[nc++] = tags[0];
        if (nsel >= 3) { cs[nc] = sel[1]; ct[nc++] = tags[1]; }
        cs[nc] = sel[nsel - 1]; ct[nc++] = tags[nsel - 1];
        snprintf(path, sizeof path, "%s/ramp_cylinder.svg", out);
        if (!write_cylinder(path, &M, &h, cs, nc, ct)) { fprintf(stderr, "ramp: cannot write '%s'\n", path); rc = 1; }
        else printf("wrote %s\n", path);
    }
    snprintf(path, sizeof path, "%s/ramp_curve.svg", out);
    if (!write_curve(path, &M, &h, snap, snap_end, F_hand)) { fprintf(stderr, "ramp: cannot write '%s'\n", path); rc = 1; }
    else printf("wrote %s\n", path);

    if (h.status != MFT_OK) rc = 1;
    mft_history_free(&h);
    return rc;
}
