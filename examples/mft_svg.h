/* examples/mft_svg.h - the small drawing kit the example programs share.
 *
 * Plain C99, static inline functions, no globals, no allocation except in
 * msvg_mft_cylinder (a patch list freed before it returns). Include it after
 * mft.h in a program that also includes the implementation.
 *
 *   msvg           an SVG document: msvg_open / msvg_close, msvg_text,
 *                  msvg_title, pixel primitives
 *   msvg_plot      a framed panel with data coordinates: real tick marks,
 *                  tick labels, axis labels (write the unit in them,
 *                  "u_z [mm]"), grid, zero lines, legend; curves (solid,
 *                  dashed, dotted, broken at NaN), markers, bars, heat maps
 *                  with a colour bar, polygons and labels in data units
 *   msvg_mft_*     the MFT pictures: the planar development of a state and
 *                  the development wrapped on the cylinder
 *   ex_progress    a "what: done/total, N s left" line on stderr for loops
 *                  longer than about a second (silent when quiet)
 *   ex_mkdir_p     create an output directory and its parents
 *
 * Text arguments are SVG markup: entities such as "&#960;" pass through,
 * write "&lt;" for "<". All coordinates of msvg_* pixel primitives are
 * pixels with y down; everything taking an msvg_plot is in data units.
 */
#ifndef MFT_SVG_H_INCLUDED
#define MFT_SVG_H_INCLUDED

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <errno.h>
#ifdef _WIN32
#include <direct.h>
#else
#include <sys/stat.h>
#include <sys/types.h>
#endif
#if defined(_POSIX_C_SOURCE) && _POSIX_C_SOURCE >= 200112L
#include <unistd.h>
#define EX_STDERR_IS_TTY() isatty(fileno(stderr))
#else
#define EX_STDERR_IS_TTY() 0 /* unknown: one line per tenth, as into a file */
#endif

#define MSVG_PI 3.14159265358979323846

/* ------------------------------------------------------------------ *
 * Document
 * ------------------------------------------------------------------ */
typedef struct msvg {
    FILE  *f;
    double w, h;
    int    nclip; /* clip-path ids handed out so far */
} msvg;

/* Open path for writing a w x h pixel picture. Returns 1, or 0 (errno set). */
static inline int msvg_open(msvg *g, const char *path, double w, double h)
{
    g->f = fopen(path, "w");
    g->w = w; g->h = h; g->nclip = 0;
    if (!g->f) return 0;
    fprintf(g->f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
                  "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" viewBox=\"0 0 %.0f %.0f\" "
                  "font-family=\"DejaVu Sans, Arial, sans-serif\">\n"
                  "<defs><marker id=\"msvg_ah\" viewBox=\"0 0 10 10\" refX=\"9\" refY=\"5\" markerWidth=\"6\" "
                  "markerHeight=\"6\" orient=\"auto-start-reverse\"><path d=\"M0,0 L10,5 L0,10 z\" fill=\"#222\"/></marker></defs>\n"
                  "<rect x=\"0\" y=\"0\" width=\"%.0f\" height=\"%.0f\" fill=\"white\"/>\n",
            w, h, w, h, w, h);
    return 1;
}
/* Finish and close. Returns 1 when everything reached the file. */
static inline int msvg_close(msvg *g)
{
    int bad;
    if (!g->f) return 0;
    fprintf(g->f, "</svg>\n");
    bad = ferror(g->f);
    bad |= fclose(g->f) != 0;
    g->f = NULL;
    return !bad;
}

static inline void msvg_vtext(msvg *g, double x, double y, double size, const char *anchor, const char *color,
                              double rot, const char *fmt, va_list ap)
{
    fprintf(g->f, "<text x=\"%.1f\" y=\"%.1f\" font-size=\"%.1f\" text-anchor=\"%s\" fill=\"%s\"", x, y, size,
            anchor ? anchor : "start", color ? color : "#222");
    if (rot != 0.0) fprintf(g->f, " transform=\"rotate(%.1f %.1f %.1f)\"", rot, x, y);
    fputc('>', g->f);
    vfprintf(g->f, fmt, ap);
    fprintf(g->f, "</text>\n");
}
/* printf-style text at pixel (x, y); anchor "start", "middle" or "end". */
static inline void msvg_text(msvg *g, double x, double y, double size, const char *anchor, const char *color,
                             const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    msvg_vtext(g, x, y, size, anchor, color, 0.0, fmt, ap);
    va_end(ap);
}
/* Same, rotated by rot degrees about (x, y) (-90: reads upwards). */
static inline void msvg_text_rot(msvg *g, double x, double y, double size, const char *anchor, const char *color,
                                 double rot, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    msvg_vtext(g, x, y, size, anchor, color, rot, fmt, ap);
    va_end(ap);
}
/* A centred title (and an optional second line) at the top of the picture. */
static inline void msvg_title(msvg *g, const char *title, const char *subtitle)
{
    msvg_text(g, g->w / 2, 24, 16, "middle", "black", "%s", title);
    if (subtitle && *subtitle) msvg_text(g, g->w / 2, 43, 12, "middle", "#444", "%s", subtitle);
}
static inline void msvg_line_px(msvg *g, double x0, double y0, double x1, double y1, const char *color, double width,
                                const char *dash)
{
    fprintf(g->f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"%s\" stroke-width=\"%.2f\"%s%s%s/>\n", x0,
            y0, x1, y1, color, width, dash ? " stroke-dasharray=\"" : "", dash ? dash : "", dash ? "\"" : "");
}
static inline void msvg_rect_px(msvg *g, double x, double y, double w, double h, const char *fill, const char *stroke,
                                double opacity)
{
    fprintf(g->f, "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" fill=\"%s\" fill-opacity=\"%.2f\" stroke=\"%s\"/>\n",
            x, y, w, h, fill ? fill : "none", opacity, stroke ? stroke : "none");
}

/* ------------------------------------------------------------------ *
 * Styles: a stroke (colour, width, dash), an optional fill, an optional
 * marker. Build them with the helpers below and adjust fields as needed.
 * ------------------------------------------------------------------ */
enum { MSVG_MARK_NONE = 0, MSVG_MARK_DOT, MSVG_MARK_CIRCLE, MSVG_MARK_SQUARE, MSVG_MARK_TRIANGLE, MSVG_MARK_DIAMOND,
       MSVG_MARK_CROSS, MSVG_MARK_BOX /* a filled legend box (areas, bars) */ };

typedef struct msvg_style {
    const char *color;   /* stroke colour ("none": no stroke)               */
    double      width;   /* stroke width [px]                               */
    const char *dash;    /* NULL solid, "6,4" dashed, "2,3" dotted          */
    const char *fill;    /* fill of polygons and filled markers (NULL none) */
    double      opacity; /* fill opacity                                    */
    int         marker;  /* MSVG_MARK_*                                     */
    double      size;    /* marker radius [px]                              */
} msvg_style;

static inline msvg_style msvg_solid(const char *color, double width)
{
    msvg_style s;
    s.color = color; s.width = width; s.dash = NULL; s.fill = NULL; s.opacity = 1.0; s.marker = MSVG_MARK_NONE; s.size = 3.0;
    return s;
}
static inline msvg_style msvg_dashed(const char *color, double width)
{
    msvg_style s = msvg_solid(color, width);
    s.dash = "6,4";
    return s;
}
static inline msvg_style msvg_dotted(const char *color, double width)
{
    msvg_style s = msvg_solid(color, width);
    s.dash = "1.5,3";
    return s;
}
/* A marker style: filled (fill = color) for kinds other than CIRCLE/CROSS,
 * which are drawn open. */
static inline msvg_style msvg_mark(int kind, const char *color, double size)
{
    msvg_style s = msvg_solid(color, 1.3);
    s.marker = kind; s.size = size;
    s.fill = (kind == MSVG_MARK_CIRCLE || kind == MSVG_MARK_CROSS) ? NULL : color;
    return s;
}
/* A filled area / bar style. */
static inline msvg_style msvg_area(const char *fill, const char *stroke, double opacity)
{
    msvg_style s = msvg_solid(stroke ? stroke : "none", 0.8);
    s.fill = fill; s.opacity = opacity; s.marker = MSVG_MARK_BOX;
    return s;
}

static inline void msvg_stroke_attrs(msvg *g, const msvg_style *s)
{
    fprintf(g->f, " stroke=\"%s\" stroke-width=\"%.2f\"", s->color ? s->color : "none", s->width);
    if (s->dash) fprintf(g->f, " stroke-dasharray=\"%s\"", s->dash);
}
/* One marker centred at pixel (x, y). */
static inline void msvg_marker_px(msvg *g, double x, double y, const msvg_style *s)
{
    double r = s->size;
    const char *fill = s->fill ? s->fill : (s->marker == MSVG_MARK_CIRCLE ? "white" : "none");
    switch (s->marker) {
    case MSVG_MARK_DOT:
    case MSVG_MARK_CIRCLE:
        fprintf(g->f, "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"%.2f\" fill=\"%s\"", x, y, r, fill);
        break;
    case MSVG_MARK_SQUARE:
    case MSVG_MARK_BOX:
        fprintf(g->f, "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" fill=\"%s\" fill-opacity=\"%.2f\"",
                x - r, y - r, 2 * r, 2 * r, fill, s->opacity);
        break;
    case MSVG_MARK_TRIANGLE:
        fprintf(g->f, "<polygon points=\"%.2f,%.2f %.2f,%.2f %.2f,%.2f\" fill=\"%s\"", x, y - 1.2 * r, x - 1.1 * r,
                y + 0.7 * r, x + 1.1 * r, y + 0.7 * r, fill);
        break;
    case MSVG_MARK_DIAMOND:
        fprintf(g->f, "<polygon points=\"%.2f,%.2f %.2f,%.2f %.2f,%.2f %.2f,%.2f\" fill=\"%s\"", x, y - 1.3 * r,
                x + r, y, x, y + 1.3 * r, x - r, y, fill);
        break;
    case MSVG_MARK_CROSS:
        fprintf(g->f, "<path d=\"M%.2f,%.2f L%.2f,%.2f M%.2f,%.2f L%.2f,%.2f\" fill=\"none\"", x - r, y - r, x + r, y + r,
                x - r, y + r, x + r, y - r);
        break;
    default: return;
    }
    fprintf(g->f, " stroke=\"%s\" stroke-width=\"%.2f\"/>\n", s->color ? s->color : "none", s->width);
}

/* ------------------------------------------------------------------ *
 * Colour maps: t in [0, 1] -> "#rrggbb" (out: 8 bytes).
 * ------------------------------------------------------------------ */
static inline void msvg_lerp_color(const double (*a)[3], int n, double t, char out[8])
{
    int i, k, c[3];
    double u;
    if (!(t >= 0.0)) t = 0.0;
    if (t > 1.0) t = 1.0;
    i = (int)(t * (n - 1));
    if (i > n - 2) i = n - 2;
    u = t * (n - 1) - i;
    for (k = 0; k < 3; ++k) c[k] = (int)(a[i][k] + u * (a[i + 1][k] - a[i][k]) + 0.5);
    sprintf(out, "#%02x%02x%02x", c[0], c[1], c[2]);
}
/* Sequential (viridis-like): dark blue -> yellow. */
static inline void msvg_color_seq(double t, char out[8])
{
    static const double a[5][3] = {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
    msvg_lerp_color(a, 5, t, out);
}
/* Diverging: t = 0 blue, 0.5 white, 1 red (signed quantities, centred on 0). */
static inline void msvg_color_div(double t, char out[8])
{
    static const double a[5][3] = {{33, 102, 172}, {146, 197, 222}, {247, 247, 247}, {244, 165, 130}, {178, 24, 43}};
    msvg_lerp_color(a, 5, t, out);
}
/* Light (1) or dark (0) background, for readable text on a cell. */
static inline int msvg_color_is_light(const char *hex)
{
    unsigned r = 0, gg = 0, b = 0;
    if (sscanf(hex + 1, "%02x%02x%02x", &r, &gg, &b) != 3) return 1;
    return 0.299 * r + 0.587 * gg + 0.114 * b > 140.0;
}

/* ------------------------------------------------------------------ *
 * Ticks: 1-2-5 steps giving about `want` intervals over [lo, hi].
 * ------------------------------------------------------------------ */
static inline double msvg_tick_step(double lo, double hi, int want)
{
    double span = hi - lo, d, m;
    if (!(span > 0.0)) return 1.0;
    d = pow(10.0, floor(log10(span / want)));
    m = span / (want * d); /* in [1, 10): the nearest of 1, 2, 5, 10 (geometrically) */
    if (m > 7.07) d *= 10.0;
    else if (m > 3.16) d *= 5.0;
    else if (m > 1.41) d *= 2.0;
    return d;
}
/* Widen [*lo, *hi] to whole tick steps (and make it non-empty). */
static inline void msvg_nice_range(double *lo, double *hi, int want)
{
    double d;
    if (!(*hi > *lo)) { double c = *lo; *lo = c - (fabs(c) > 0 ? 0.1 * fabs(c) : 1.0); *hi = c + (fabs(c) > 0 ? 0.1 * fabs(c) : 1.0); }
    d = msvg_tick_step(*lo, *hi, want);
    *lo = floor(*lo / d + 1e-9) * d;
    *hi = ceil(*hi / d - 1e-9) * d;
}
/* Grow [*lo, *hi] to hold v (NaN ignored). Start from lo = HUGE_VAL, hi = -HUGE_VAL. */
static inline void msvg_grow(double *lo, double *hi, double v)
{
    if (v != v) return;
    if (v < *lo) *lo = v;
    if (v > *hi) *hi = v;
}
static inline void msvg_fmt_tick(char *buf, size_t n, double v, double step)
{
    if (fabs(v) < 1e-9 * step) v = 0.0;
    snprintf(buf, n, "%.*f", step >= 1.0 ? 0 : (int)ceil(-log10(step) - 1e-9), v);
    if (fabs(v) >= 1e5 || (fabs(v) > 0 && fabs(v) < 1e-4)) snprintf(buf, n, "%.3g", v);
}

/* ------------------------------------------------------------------ *
 * Plot panel
 * ------------------------------------------------------------------ */
#define MSVG_LEGEND_MAX 12
enum { MSVG_LEGEND_TOP_LEFT = 0, MSVG_LEGEND_TOP_RIGHT, MSVG_LEGEND_BOTTOM_LEFT, MSVG_LEGEND_BOTTOM_RIGHT,
       MSVG_LEGEND_BELOW /* one row under the panel */, MSVG_LEGEND_RIGHT /* a column right of the panel */ };

typedef struct msvg_plot {
    msvg  *g;
    double px, py, pw, ph;     /* frame [px]                            */
    double x0, x1, y0, y1;     /* data range                            */
    int    clip;               /* clip-path id of the frame             */
    int    legend_at;          /* MSVG_LEGEND_*                         */
    int    nleg;
    msvg_style leg_style[MSVG_LEGEND_MAX];
    char   leg_text[MSVG_LEGEND_MAX][120];
} msvg_plot;

static inline double msvg_X(const msvg_plot *p, double x) { return p->px + p->pw * (x - p->x0) / (p->x1 - p->x0); }
static inline double msvg_Y(const msvg_plot *p, double y) { return p->py + p->ph * (p->y1 - y) / (p->y1 - p->y0); }

/* Ticks of one axis (axis 0 = x, 1 = y): marks outward, labels, light grid. */
static inline void msvg_axis_ticks(msvg_plot *p, int axis, int grid)
{
    double lo = axis ? p->y0 : p->x0, hi = axis ? p->y1 : p->x1;
    double d = msvg_tick_step(lo, hi, axis ? 5 : 6), v;
    char buf[40];
    for (v = ceil(lo / d - 1e-9) * d; v <= hi + 1e-9 * d; v += d) {
        msvg_fmt_tick(buf, sizeof buf, v, d);
        if (axis == 0) {
            double x = msvg_X(p, v);
            if (grid) msvg_line_px(p->g, x, p->py, x, p->py + p->ph, "#e6e6e6", 0.6, NULL);
            msvg_line_px(p->g, x, p->py + p->ph, x, p->py + p->ph + 5, "#333", 1.0, NULL);
            msvg_text(p->g, x, p->py + p->ph + 17, 11, "middle", "#333", "%s", buf);
        } else {
            double y = msvg_Y(p, v);
            if (grid) msvg_line_px(p->g, p->px, y, p->px + p->pw, y, "#e6e6e6", 0.6, NULL);
            msvg_line_px(p->g, p->px - 5, y, p->px, y, "#333", 1.0, NULL);
            msvg_text(p->g, p->px - 8, y + 4, 11, "end", "#333", "%s", buf);
        }
    }
}

/* Start a panel: frame at pixel (px, py), size pw x ph, data range
 * [x0, x1] x [y0, y1]; draws grid, tick marks and labels and the axis
 * labels (give the unit: "end force F [N]"; NULL or "" for none) and a
 * title above the frame (may be NULL). Leave ~60 px left of the frame for
 * the y labels and ~40 px below it for the x labels. */
static inline void msvg_plot_begin(msvg_plot *p, msvg *g, double px, double py, double pw, double ph, double x0,
                                   double x1, double y0, double y1, const char *xlabel, const char *ylabel,
                                   const char *title)
{
    memset(p, 0, sizeof *p);
    p->g = g; p->px = px; p->py = py; p->pw = pw; p->ph = ph;
    if (!(x1 > x0)) { x0 -= 0.5; x1 = x0 + 1.0; }
    if (!(y1 > y0)) { y0 -= 0.5; y1 = y0 + 1.0; }
    p->x0 = x0; p->x1 = x1; p->y0 = y0; p->y1 = y1;
    p->legend_at = MSVG_LEGEND_TOP_LEFT;
    p->clip = ++g->nclip;
    fprintf(g->f, "<clipPath id=\"msvg_c%d\"><rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\"/></clipPath>\n",
            p->clip, px, py, pw, ph);
    msvg_rect_px(g, px, py, pw, ph, "#fcfcfc", NULL, 1.0);
    msvg_axis_ticks(p, 0, 1);
    msvg_axis_ticks(p, 1, 1);
    msvg_rect_px(g, px, py, pw, ph, NULL, "#555", 1.0);
    if (xlabel && *xlabel) msvg_text(g, px + pw / 2, py + ph + 34, 12, "middle", "#111", "%s", xlabel);
    if (ylabel && *ylabel) msvg_text_rot(g, px - 48, py + ph / 2, 12, "middle", "#111", -90.0, "%s", ylabel);
    if (title && *title) msvg_text(g, px, py - 8, 13, "start", "black", "%s", title);
}
/* A panel with equal scales on both axes (drawings in mm): the frame is
 * (x1-x0)*scale by (y1-y0)*scale pixels. */
static inline void msvg_plot_begin_equal(msvg_plot *p, msvg *g, double px, double py, double scale, double x0,
                                         double x1, double y0, double y1, const char *xlabel, const char *ylabel,
                                         const char *title)
{
    msvg_plot_begin(p, g, px, py, (x1 - x0) * scale, (y1 - y0) * scale, x0, x1, y0, y1, xlabel, ylabel, title);
}
/* Clip what follows to the frame (pair with msvg_clip_end). */
static inline void msvg_clip_begin(msvg_plot *p) { fprintf(p->g->f, "<g clip-path=\"url(#msvg_c%d)\">\n", p->clip); }
static inline void msvg_clip_end(msvg_plot *p) { fprintf(p->g->f, "</g>\n"); }
/* v, or 0 when |v| < eps (no "-0.000" in printed values). */
static inline double msvg_clean(double v, double eps) { return fabs(v) < eps ? 0.0 : v; }
/* Thin dark lines at y = 0 and x = 0 where they fall inside the range. */
static inline void msvg_zero_lines(msvg_plot *p)
{
    if (p->y0 < 0.0 && p->y1 > 0.0) msvg_line_px(p->g, p->px, msvg_Y(p, 0.0), p->px + p->pw, msvg_Y(p, 0.0), "#444", 1.0, NULL);
    if (p->x0 < 0.0 && p->x1 > 0.0) msvg_line_px(p->g, msvg_X(p, 0.0), p->py, msvg_X(p, 0.0), p->py + p->ph, "#444", 1.0, NULL);
}
/* Horizontal / vertical reference line at a data value, with an optional
 * label at its right (hline) or top (vline) end. */
static inline void msvg_hline(msvg_plot *p, double y, msvg_style s, const char *label)
{
    double Y = msvg_Y(p, y);
    if (!(y >= p->y0 && y <= p->y1)) return;
    msvg_line_px(p->g, p->px, Y, p->px + p->pw, Y, s.color, s.width, s.dash);
    if (label && *label) msvg_text(p->g, p->px + p->pw - 4, Y - 4, 11, "end", s.color, "%s", label);
}
static inline void msvg_vline(msvg_plot *p, double x, msvg_style s, const char *label)
{
    double X = msvg_X(p, x);
    if (!(x >= p->x0 && x <= p->x1)) return;
    msvg_line_px(p->g, X, p->py, X, p->py + p->ph, s.color, s.width, s.dash);
    if (label && *label) msvg_text(p->g, X + 4, p->py + 13, 11, "start", s.color, "%s", label);
}
/* Add a legend entry (drawn by msvg_plot_end) showing the style. */
static inline void msvg_legend(msvg_plot *p, msvg_style s, const char *label)
{
    if (p->nleg >= MSVG_LEGEND_MAX) return;
    p->leg_style[p->nleg] = s;
    snprintf(p->leg_text[p->nleg], sizeof p->leg_text[0], "%s", label);
    p->nleg++;
}
static inline void msvg_legend_sample(msvg *g, double x, double y, const msvg_style *s)
{
    if (s->marker == MSVG_MARK_BOX) {
        msvg_rect_px(g, x, y - 6, 22, 12, s->fill, s->color, s->opacity);
        return;
    }
    if (s->color && strcmp(s->color, "none") && s->width > 0 && !(s->marker && s->marker != MSVG_MARK_NONE && !s->dash && s->width < 1.5))
        msvg_line_px(g, x, y, x + 22, y, s->color, s->width, s->dash);
    if (s->marker) msvg_marker_px(g, x + 11, y, s);
}
/* Draw the legend (if any) and close the panel. */
static inline void msvg_plot_end(msvg_plot *p)
{
    msvg *g = p->g;
    double wmax = 0.0, bw, bh, x, y;
    int i;
    if (p->nleg == 0) return;
    for (i = 0; i < p->nleg; ++i) {
        double w = 6.2 * (double)strlen(p->leg_text[i]); /* rough width of 11 px text */
        if (w > wmax) wmax = w;
    }
    if (p->legend_at == MSVG_LEGEND_BELOW) {
        x = p->px; y = p->py + p->ph + 54;
        for (i = 0; i < p->nleg; ++i) {
            msvg_legend_sample(g, x, y - 4, &p->leg_style[i]);
            msvg_text(g, x + 28, y, 11, "start", "#222", "%s", p->leg_text[i]);
            x += 40 + 6.2 * (double)strlen(p->leg_text[i]);
        }
        return;
    }
    bw = wmax + 44; bh = 17.0 * p->nleg + 8;
    switch (p->legend_at) {
    case MSVG_LEGEND_TOP_RIGHT: x = p->px + p->pw - bw - 8; y = p->py + 8; break;
    case MSVG_LEGEND_BOTTOM_LEFT: x = p->px + 8; y = p->py + p->ph - bh - 8; break;
    case MSVG_LEGEND_BOTTOM_RIGHT: x = p->px + p->pw - bw - 8; y = p->py + p->ph - bh - 8; break;
    case MSVG_LEGEND_RIGHT: x = p->px + p->pw + 14; y = p->py; break;
    default: x = p->px + 8; y = p->py + 8; break;
    }
    msvg_rect_px(g, x, y, bw, bh, "white", "#bbb", 0.92);
    for (i = 0; i < p->nleg; ++i) {
        double yy = y + 14 + 17.0 * i;
        msvg_legend_sample(g, x + 8, yy - 4, &p->leg_style[i]);
        msvg_text(g, x + 36, yy, 11, "start", "#222", "%s", p->leg_text[i]);
    }
}

/* A curve through (x[i*sx], y[i*sy]) for i < n, strides in BYTES between
 * consecutive values (sizeof(double) for plain arrays, sizeof(record) to
 * plot a field of an array of structs). NaN breaks the curve; clipped to the
 * frame. Markers are drawn at every point when s.marker is set. */
static inline void msvg_curve_stride(msvg_plot *p, const double *x, size_t sx, const double *y, size_t sy, int n,
                                     msvg_style s)
{
    int i, open = 0;
    const char *bx = (const char *)x, *by = (const char *)y;
    fprintf(p->g->f, "<g clip-path=\"url(#msvg_c%d)\">\n", p->clip);
    if (s.color && strcmp(s.color, "none") && s.width > 0 && !(s.marker && !s.dash && s.width < 1.5 && s.marker != MSVG_MARK_NONE)) {
        for (i = 0; i < n; ++i) {
            double xv = *(const double *)(const void *)(bx + sx * (size_t)i), yv = *(const double *)(const void *)(by + sy * (size_t)i);
            if (xv != xv || yv != yv) {
                if (open) { fprintf(p->g->f, "\" fill=\"none\" stroke-linejoin=\"round\""); msvg_stroke_attrs(p->g, &s); fprintf(p->g->f, "/>\n"); }
                open = 0;
                continue;
            }
            if (!open) { fprintf(p->g->f, "<polyline points=\""); open = 1; }
            fprintf(p->g->f, "%.2f,%.2f ", msvg_X(p, xv), msvg_Y(p, yv));
        }
        if (open) { fprintf(p->g->f, "\" fill=\"none\" stroke-linejoin=\"round\""); msvg_stroke_attrs(p->g, &s); fprintf(p->g->f, "/>\n"); }
    }
    if (s.marker)
        for (i = 0; i < n; ++i) {
            double xv = *(const double *)(const void *)(bx + sx * (size_t)i), yv = *(const double *)(const void *)(by + sy * (size_t)i);
            if (xv == xv && yv == yv) msvg_marker_px(p->g, msvg_X(p, xv), msvg_Y(p, yv), &s);
        }
    fprintf(p->g->f, "</g>\n");
}
/* A curve through plain arrays x[i], y[i]. A style with a marker and a thin
 * solid stroke (msvg_mark) draws markers only. */
static inline void msvg_curve(msvg_plot *p, const double *x, const double *y, int n, msvg_style s)
{
    msvg_curve_stride(p, x, sizeof(double), y, sizeof(double), n, s);
}
/* One marker at a data point. */
static inline void msvg_point(msvg_plot *p, double x, double y, msvg_style s)
{
    if (x == x && y == y) msvg_marker_px(p->g, msvg_X(p, x), msvg_Y(p, y), &s);
}
/* Text at a data point, offset (dx, dy) pixels. */
static inline void msvg_label(msvg_plot *p, double x, double y, double dx, double dy, double size, const char *anchor,
                              const char *color, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    msvg_vtext(p->g, msvg_X(p, x) + dx, msvg_Y(p, y) + dy, size, anchor, color, 0.0, fmt, ap);
    va_end(ap);
}
/* Polygon (closed != 0) or polyline through n data points xy[2i], xy[2i+1]. */
static inline void msvg_poly(msvg_plot *p, const double *xy, int n, int closed, msvg_style s)
{
    int i;
    fprintf(p->g->f, "<%s points=\"", closed ? "polygon" : "polyline");
    for (i = 0; i < n; ++i) fprintf(p->g->f, "%.2f,%.2f ", msvg_X(p, xy[2 * i]), msvg_Y(p, xy[2 * i + 1]));
    fprintf(p->g->f, "\" fill=\"%s\" fill-opacity=\"%.2f\" stroke-linejoin=\"round\"", s.fill ? s.fill : "none", s.opacity);
    msvg_stroke_attrs(p->g, &s);
    fprintf(p->g->f, "/>\n");
}
/* Segment between two data points; heads: 0 none, 1 arrow at the end, 2 both. */
static inline void msvg_segment(msvg_plot *p, double x0, double y0, double x1, double y1, msvg_style s, int heads)
{
    fprintf(p->g->f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\"", msvg_X(p, x0), msvg_Y(p, y0), msvg_X(p, x1),
            msvg_Y(p, y1));
    msvg_stroke_attrs(p->g, &s);
    fprintf(p->g->f, "%s%s/>\n", heads >= 1 ? " marker-end=\"url(#msvg_ah)\"" : "", heads >= 2 ? " marker-start=\"url(#msvg_ah)\"" : "");
}
/* Bars (a histogram): bar i spans [lo + i w, lo + (i+1) w], w = (hi-lo)/n,
 * height v[i]; the count is written above each nonzero bar when label. */
static inline void msvg_bars(msvg_plot *p, double lo, double hi, const double *v, int n, msvg_style s, int label)
{
    int i;
    double w = (hi - lo) / n, base = p->y0 > 0.0 ? p->y0 : 0.0;
    for (i = 0; i < n; ++i) {
        double xa = msvg_X(p, lo + i * w), xb = msvg_X(p, lo + (i + 1) * w), ya = msvg_Y(p, v[i]), yb = msvg_Y(p, base);
        if (v[i] == 0.0) continue;
        msvg_rect_px(p->g, xa + 0.5, ya < yb ? ya : yb, xb - xa - 1.0, fabs(yb - ya), s.fill, s.color, s.opacity);
        if (label) msvg_text(p->g, 0.5 * (xa + xb), (ya < yb ? ya : yb) - 3, 9, "middle", "#222", "%g", v[i]);
    }
}

/* Heat map over the whole data range: nx by ny equal cells, v[ix*ny + iy]
 * (ix along x). Colour: t = (v - lo)/(hi - lo) through msvg_color_seq, or
 * msvg_color_div when diverging (then lo = -hi is natural). NaN cells are
 * grey and marked "n/c" (no converged value). labels (nx*ny, may be NULL,
 * entries may be NULL) are written in each cell. */
static inline void msvg_heatmap(msvg_plot *p, int nx, int ny, const double *v, double lo, double hi, int diverging,
                                const char *const *labels)
{
    int i, j;
    double cw = p->pw / nx, ch = p->ph / ny, fs = ch < 30 ? 8 : 9;
    char col[8];
    for (i = 0; i < nx; ++i)
        for (j = 0; j < ny; ++j) {
            double val = v[i * ny + j], x = p->px + i * cw, y = p->py + (ny - 1 - j) * ch;
            const char *lab = labels ? labels[i * ny + j] : NULL;
            if (val != val) {
                msvg_rect_px(p->g, x, y, cw, ch, "#bdbdbd", "white", 1.0);
                msvg_text(p->g, x + cw / 2, y + ch / 2 + 3, fs, "middle", "#222", "n/c");
                continue;
            }
            if (diverging) msvg_color_div(hi > lo ? (val - lo) / (hi - lo) : 0.5, col);
            else msvg_color_seq(hi > lo ? (val - lo) / (hi - lo) : 0.5, col);
            msvg_rect_px(p->g, x, y, cw + 0.3, ch + 0.3, col, NULL, 1.0);
            if (lab && *lab)
                msvg_text(p->g, x + cw / 2, y + ch / 2 + 3, fs, "middle", msvg_color_is_light(col) ? "#111" : "white", "%s", lab);
        }
    msvg_rect_px(p->g, p->px, p->py, p->pw, p->ph, NULL, "#555", 1.0);
}
/* Colour bar right of the panel with its own ticks and label (unit!). */
static inline void msvg_colorbar(msvg_plot *p, double lo, double hi, int diverging, const char *label)
{
    msvg_plot c;
    int k;
    char col[8];
    double x = p->px + p->pw + 16, w = 14;
    memset(&c, 0, sizeof c);
    c.g = p->g; c.px = x; c.py = p->py; c.pw = w; c.ph = p->ph; c.x0 = 0; c.x1 = 1; c.y0 = lo; c.y1 = hi > lo ? hi : lo + 1;
    for (k = 0; k < 64; ++k) {
        if (diverging) msvg_color_div((k + 0.5) / 64.0, col);
        else msvg_color_seq((k + 0.5) / 64.0, col);
        msvg_rect_px(p->g, x, p->py + p->ph * (63 - k) / 64.0, w, p->ph / 64.0 + 1.0, col, NULL, 1.0);
    }
    msvg_rect_px(p->g, x, p->py, w, p->ph, NULL, "#555", 1.0);
    {
        double d = msvg_tick_step(c.y0, c.y1, 5), v;
        char buf[40];
        for (v = ceil(c.y0 / d - 1e-9) * d; v <= c.y1 + 1e-9 * d; v += d) {
            double y = msvg_Y(&c, v);
            msvg_fmt_tick(buf, sizeof buf, v, d);
            msvg_line_px(p->g, x + w, y, x + w + 4, y, "#333", 1.0, NULL);
            msvg_text(p->g, x + w + 7, y + 4, 10, "start", "#333", "%s", buf);
        }
    }
    if (label && *label) msvg_text_rot(p->g, x + w + 52, p->py + p->ph / 2, 12, "middle", "#111", -90.0, "%s", label);
}

/* ------------------------------------------------------------------ *
 * Progress line on stderr: "what: done/total, 12 s left" for loops of more
 * than about a second; nothing when quiet or when the loop is quick.
 * ------------------------------------------------------------------ */
typedef struct ex_progress {
    const char *what;
    int    total, quiet, shown, tty, last_tenth;
    double t0, last;
} ex_progress;

static inline double ex_now(void)
{
#if defined(CLOCK_MONOTONIC) && !defined(_WIN32)
    struct timespec ts;
    if (clock_gettime(CLOCK_MONOTONIC, &ts) == 0) return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
#endif
    return (double)clock() / CLOCKS_PER_SEC;
}
static inline void ex_progress_begin(ex_progress *p, const char *what, int total, int quiet)
{
    p->what = what; p->total = total; p->quiet = quiet; p->shown = 0; p->last_tenth = 0;
    p->tty = EX_STDERR_IS_TTY();
    p->t0 = p->last = ex_now();
}
/* done items of total are finished. On a terminal one line is rewritten at
 * most ~4 times a second; into a file or pipe a line is added per tenth.
 * Nothing in the first 0.7 s. */
static inline void ex_progress_step(ex_progress *p, int done)
{
    double t = ex_now(), el = t - p->t0;
    int tenth = p->total > 0 ? 10 * done / p->total : 10;
    if (p->quiet || el < 0.7) return;
    if (p->tty ? (t - p->last < 0.25 && done < p->total) : tenth <= p->last_tenth) return;
    p->last = t;
    p->last_tenth = tenth;
    p->shown = 1;
    if (p->tty) fputc('\r', stderr);
    if (done > 0 && done < p->total)
        fprintf(stderr, "%s: %d/%d, %.0f s elapsed, ~%.0f s left   ", p->what, done, p->total, el,
                el * (p->total - done) / done);
    else
        fprintf(stderr, "%s: %d/%d, %.0f s elapsed              ", p->what, done, p->total, el);
    if (!p->tty) fputc('\n', stderr);
    fflush(stderr);
}
/* Close the line (prints the total time when a line was shown). */
static inline void ex_progress_end(ex_progress *p)
{
    if (p->quiet || !p->shown) return;
    fprintf(stderr, "%s%s: %d/%d done in %.1f s\n", p->tty ? "\r" : "", p->what, p->total, p->total, ex_now() - p->t0);
}
/* Adapter for the library's progress callbacks (mft_qs_opts.progress,
 * mft_dyn_opts.progress): pass the ex_progress as the user pointer. */
static inline void ex_progress_cb(void *user, int done, int total)
{
    ex_progress *p = (ex_progress *)user;
    p->total = total;
    ex_progress_step(p, done);
}

/* mkdir -p. Returns 1, or 0 with a message on stderr. */
static inline int ex_mkdir_p(const char *dir)
{
    char buf[1024];
    size_t i, n = strlen(dir);
    if (n == 0 || n >= sizeof buf) { fprintf(stderr, "output directory name empty or too long\n"); return 0; }
    memcpy(buf, dir, n + 1);
    for (i = 1; i <= n; ++i) {
        int rc;
        if (buf[i] != '/' && buf[i] != 0) continue;
        buf[i] = 0;
#ifdef _WIN32
        rc = _mkdir(buf);
#else
        rc = mkdir(buf, 0777);
#endif
        if (rc != 0 && errno != EEXIST) {
            fprintf(stderr, "cannot create directory '%s': %s\n", buf, strerror(errno));
            return 0;
        }
        if (i < n) buf[i] = '/';
    }
    return 1;
}
/* 1 if flag (e.g. "--quiet") is among argv[1..argc-1]. */
static inline int ex_has_flag(int argc, char **argv, const char *flag)
{
    int i;
    for (i = 1; i < argc; ++i)
        if (!strcmp(argv[i], flag)) return 1;
    return 0;
}

/* The examples' command-line check, one for all: "--help" or "-h" prints
 * usage on stdout and gives 0; a word that starts with '-' (and is not a
 * negative number) and is not among the space-separated options of known
 * prints "prog: unknown option X" and usage on stderr and gives 2; else -1
 * (go on). An option listed with a trailing '=' ("--md=") takes a value,
 * which is skipped; one without its value gives 2 too. */
static inline int ex_is_option(const char *a)
{
    return a[0] == '-' && a[1] != 0 && !(a[1] >= '0' && a[1] <= '9') && a[1] != '.';
}
static inline int ex_check_args(int argc, char **argv, const char *usage, const char *known)
{
    int i;
    for (i = 1; i < argc; ++i)
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) { fputs(usage, stdout); return 0; }
    for (i = 1; i < argc; ++i) {
        const char *k = known, *a = argv[i];
        size_t n = strlen(a);
        int found = 0;
        if (!ex_is_option(a)) continue;
        while (*k && !found) {
            size_t m = strcspn(k, " ");
            if (m == n && !strncmp(k, a, n)) found = 1;
            else if (m == n + 1 && k[n] == '=' && !strncmp(k, a, n)) found = 2;
            k += m;
            while (*k == ' ') ++k;
        }
        if (found == 2 && i + 1 >= argc) {
            fprintf(stderr, "%s: %s needs a value\n%s", argv[0], a, usage);
            return 2;
        }
        if (!found) { fprintf(stderr, "%s: unknown option %s\n%s", argv[0], a, usage); return 2; }
        if (found == 2) ++i;
    }
    return -1;
}

/* ------------------------------------------------------------------ *
 * MFT pictures (need mft.h declared before this header).
 * ------------------------------------------------------------------ */
#ifdef MFT_H_INCLUDED
#define MSVG_COL_EL1 "#c9d6e8"
#define MSVG_COL_EL2 "#efd9b4"
#define MSVG_COL_CLOSED "#1f5fbf"
#define MSVG_COL_OPEN "#d62728"

static inline const double *msvg_mft_node(const double *X, int m, int nd) { return X + (m * MFT_NODES + nd) * 2; }

/* Vertices of the parts of the development (global coordinates [z, s]):
 * part 0 = element 1 (A B C D), 1 = element 2 (E F G), 2 = the helical
 * strip (D C F E), 3 = the circular fold strip after module m (B C F of m,
 * G E D A of m+1). Returns the vertex count. */
static inline int msvg_mft_part(const double *X, int m, int part, double *xy)
{
    static const int e1[4] = {MFT_NODE_A, MFT_NODE_B, MFT_NODE_C, MFT_NODE_D};
    static const int e2[3] = {MFT_NODE_E, MFT_NODE_F, MFT_NODE_G};
    static const int hs[4] = {MFT_NODE_D, MFT_NODE_C, MFT_NODE_F, MFT_NODE_E};
    static const int c0[3] = {MFT_NODE_B, MFT_NODE_C, MFT_NODE_F};
    static const int c1[4] = {MFT_NODE_G, MFT_NODE_E, MFT_NODE_D, MFT_NODE_A};
    int i;
    if (part == 0) { for (i = 0; i < 4; ++i) memcpy(xy + 2 * i, msvg_mft_node(X, m, e1[i]), 2 * sizeof(double)); return 4; }
    if (part == 1) { for (i = 0; i < 3; ++i) memcpy(xy + 2 * i, msvg_mft_node(X, m, e2[i]), 2 * sizeof(double)); return 3; }
    if (part == 2) { for (i = 0; i < 4; ++i) memcpy(xy + 2 * i, msvg_mft_node(X, m, hs[i]), 2 * sizeof(double)); return 4; }
    for (i = 0; i < 3; ++i) memcpy(xy + 2 * i, msvg_mft_node(X, m, c0[i]), 2 * sizeof(double));
    for (i = 0; i < 4; ++i) memcpy(xy + 6 + 2 * i, msvg_mft_node(X, m + 1, c1[i]), 2 * sizeof(double));
    return 7;
}
/* Fold bits of state x in S11 order (free end first), and the open flag of
 * the helical fold of module m / the circular fold of interface j. */
static inline int msvg_mft_helical_open(const mft_model *M, const int *bits, int m) { return bits[2 * (M->N - 1 - m)]; }
static inline int msvg_mft_circular_open(const mft_model *M, const int *bits, int j) { return bits[2 * (M->N - 2 - j) + 1]; }
/* Number of open circular folds of state x. */
static inline int msvg_mft_open_circular(const mft_model *M, const double *x)
{
    int bits[2 * MFT_MAX_MODULES], j, n = 0;
    mft_fold_states(M, x, bits);
    for (j = 0; j + 1 < M->N; ++j) n += msvg_mft_circular_open(M, bits, j) != 0;
    return n;
}
/* End point P on face B-C of module N-1 (global [z, s]). */
static inline void msvg_mft_end_point(const mft_model *M, const double *X, double P[2])
{
    const double *B = msvg_mft_node(X, M->N - 1, MFT_NODE_B), *C = msvg_mft_node(X, M->N - 1, MFT_NODE_C);
    double e = M->end_s / M->H;
    P[0] = B[0] + e * (C[0] - B[0]);
    P[1] = B[1] + e * (C[1] - B[1]);
}
/* Range [z0, z1] x [s0, s1] of the development of the states x[k] (k < n),
 * widened by margin [mm]. Start from z0 = s0 = HUGE_VAL, z1 = s1 = -HUGE_VAL
 * to collect several calls. */
static inline void msvg_mft_extent(const mft_model *M, const double *x, double margin, double r[4])
{
    double X[MFT_MAX_MODULES * MFT_NODES * 2];
    int i;
    mft_global_nodes(M, x, X);
    for (i = 0; i < M->N * MFT_NODES; ++i) {
        msvg_grow(&r[0], &r[1], X[2 * i] - margin); msvg_grow(&r[0], &r[1], X[2 * i] + margin);
        msvg_grow(&r[2], &r[3], X[2 * i + 1] - margin); msvg_grow(&r[2], &r[3], X[2 * i + 1] + margin);
    }
}

/* The planar development of state x into an equal-scale panel (axes z [mm],
 * s [mm]): elements, folds blue (closed) / red (open) by mft_fold_states,
 * the connector type on each circular fold, the hatched clamped base and
 * the end point P. */
static inline void msvg_mft_planar(msvg_plot *p, const mft_model *M, const double *x)
{
    double X[MFT_MAX_MODULES * MFT_NODES * 2], xy[16], P[2], v;
    int bits[2 * MFT_MAX_MODULES], m, j, n;
    msvg_style el1 = msvg_area(MSVG_COL_EL1, "#4a5a70", 1.0), el2 = msvg_area(MSVG_COL_EL2, "#7a6030", 1.0), fs;
    mft_global_nodes(M, x, X);
    mft_fold_states(M, x, bits);
    msvg_clip_begin(p);
    msvg_segment(p, 0.0, 0.0, 0.0, M->H, msvg_solid("#333", 3.0), 0);
    for (v = 0.2; v < M->H; v += 0.5) msvg_segment(p, 0.0, v, -0.35, v - 0.35, msvg_solid("#333", 0.8), 0);
    for (m = 0; m < M->N; ++m) {
        n = msvg_mft_part(X, m, 0, xy); msvg_poly(p, xy, n, 1, el1);
        n = msvg_mft_part(X, m, 1, xy); msvg_poly(p, xy, n, 1, el2);
    }
    for (m = 0; m < M->N; ++m) {
        const char *c = msvg_mft_helical_open(M, bits, m) ? MSVG_COL_OPEN : MSVG_COL_CLOSED;
        fs = msvg_area(c, c, 0.45); fs.width = 1.6;
        n = msvg_mft_part(X, m, 2, xy); msvg_poly(p, xy, n, 1, fs);
    }
    for (j = 0; j + 1 < M->N; ++j) {
        const char *c = msvg_mft_circular_open(M, bits, j) ? MSVG_COL_OPEN : MSVG_COL_CLOSED;
        fs = msvg_area(c, c, 0.40); fs.width = 1.6;
        n = msvg_mft_part(X, j, 3, xy); msvg_poly(p, xy, n, 1, fs);
        msvg_label(p, 0.5 * (msvg_mft_node(X, j, MFT_NODE_B)[0] + msvg_mft_node(X, j + 1, MFT_NODE_A)[0]), 0.5 * M->H, 0, 3, 9,
                   "middle", "#222", "%s", M->con[j] == MFT_CON_SPC ? "SPC" : "TPC");
    }
    msvg_mft_end_point(M, X, P);
    msvg_point(p, P[0], P[1], msvg_mark(MSVG_MARK_DOT, "black", 4.0));
    msvg_label(p, P[0], P[1], 6, -5, 10, "start", "black", "P");
    msvg_clip_end(p);
}
/* Legend entries for msvg_mft_planar / msvg_mft_cylinder. */
static inline void msvg_mft_legend(msvg_plot *p)
{
    msvg_legend(p, msvg_area(MSVG_COL_EL1, "#4a5a70", 1.0), "element 1 (A-B-C-D)");
    msvg_legend(p, msvg_area(MSVG_COL_EL2, "#7a6030", 1.0), "element 2 (E-F-G)");
    msvg_legend(p, msvg_area(MSVG_COL_CLOSED, MSVG_COL_CLOSED, 0.6), "fold closed");
    msvg_legend(p, msvg_area(MSVG_COL_OPEN, MSVG_COL_OPEN, 0.6), "fold open");
    msvg_legend(p, msvg_mark(MSVG_MARK_DOT, "black", 4.0), "end point P");
}

/* A traced equilibrium path (mft_continue) on a panel: x = the end
 * displacement end_uz (xsel 0) or the parameter lambda (xsel 1), y = the
 * axial reaction. Runs of equal stability are drawn apart, `stable` for the
 * stable points and `unstable` for the others; a point for which other_if
 * (may be NULL) returns nonzero belongs to an `other` run instead (e.g.
 * inadmissible states). With marks, the special points are marked: limit
 * points (black triangles), branch points (green squares), contact changes
 * (grey open circles); msvg_mft_path_legend adds their legend entries.
 * Returns 1, or 0 when out of memory. */
static inline int msvg_mft_path(msvg_plot *p, const mft_path *P, int xsel, msvg_style stable, msvg_style unstable,
                                msvg_style other, int (*other_if)(void *, const mft_path_point *), void *user, int marks)
{
    double *xy;
    int i = 0;
    if (P->count < 1) return 1;
    xy = (double *)malloc(sizeof(double) * 2 * (size_t)P->count);
    if (!xy) return 0;
    while (i + 1 < P->count) {
        const mft_path_point *q = &P->pt[i + 1];
        /* the run from point i: every following point of q's class */
        int cls = other_if && other_if(user, q) ? 2 : q->stable == 1, n = 0, j = i;
        for (;;) {
            const mft_path_point *r = &P->pt[j];
            xy[n] = xsel ? r->lambda : r->end_uz;
            xy[P->count + n] = r->reaction;
            ++n;
            if (j + 1 >= P->count) break;
            r = &P->pt[j + 1];
            if ((other_if && other_if(user, r) ? 2 : r->stable == 1) != cls) break;
            ++j;
        }
        msvg_curve(p, xy, xy + P->count, n, cls == 2 ? other : cls ? stable : unstable);
        i = j;
    }
    free(xy);
    if (marks)
        for (i = 0; i < P->count; ++i) {
            const mft_path_point *q = &P->pt[i];
            double x = xsel ? q->lambda : q->end_uz;
            if (q->kind == MFT_PT_FOLD) msvg_point(p, x, q->reaction, msvg_mark(MSVG_MARK_TRIANGLE, "black", 4.0));
            else if (q->kind == MFT_PT_BRANCH) msvg_point(p, x, q->reaction, msvg_mark(MSVG_MARK_SQUARE, "#1a9a3a", 3.0));
            else if (q->kind == MFT_PT_CONTACT) msvg_point(p, x, q->reaction, msvg_mark(MSVG_MARK_CIRCLE, "#777", 2.5));
        }
    return 1;
}
/* Legend entries of msvg_mft_path's special points (contact: with_contact). */
static inline void msvg_mft_path_legend(msvg_plot *p, int with_contact)
{
    msvg_legend(p, msvg_mark(MSVG_MARK_TRIANGLE, "black", 4.0), "limit point (the parameter turns)");
    msvg_legend(p, msvg_mark(MSVG_MARK_SQUARE, "#1a9a3a", 3.0), "branch point");
    if (with_contact) msvg_legend(p, msvg_mark(MSVG_MARK_CIRCLE, "#777", 2.5), "contact change");
}

/* The development wrapped on the cylinder of radius R, (z, s) ->
 * (z, R cos(s/R), R sin(s/R)), seen by an orthographic camera turned by yaw
 * about the vertical and tilted down by pitch (degrees), painted back to
 * front in thin bands. Projected coordinates are millimetres; they go into
 * the panel p (an equal-scale panel; msvg_mft_cylinder_extent gives its
 * range). Returns 1, or 0 when out of memory. */
typedef struct msvg_patch {
    double depth;
    int    n;            /* vertices; 2 = an edge segment */
    double xy[2 * 12];
    char   color[8];
    double width, opacity;
} msvg_patch;

typedef struct msvg_scene {
    msvg_patch *p;
    int    n, cap;
    double R, cy, sy, cp, sp; /* radius, cos/sin of yaw and of pitch */
} msvg_scene;

static inline void msvg_scene_project(const msvg_scene *S, double z, double s, double *u, double *v, double *depth)
{
    double th = s / S->R, X = z, Y = S->R * cos(th), Z = S->R * sin(th);
    double x1 = X * S->cy - Y * S->sy, y1 = X * S->sy + Y * S->cy;
    *u = x1;
    *v = -y1 * S->sp + Z * S->cp;
    *depth = y1 * S->cp + Z * S->sp;
}
static inline msvg_patch *msvg_scene_add(msvg_scene *S)
{
    if (S->n == S->cap) {
        int nc = S->cap ? 2 * S->cap : 1024;
        msvg_patch *np = (msvg_patch *)realloc(S->p, sizeof(msvg_patch) * (size_t)nc);
        if (!np) return NULL;
        S->p = np; S->cap = nc;
    }
    memset(&S->p[S->n], 0, sizeof(msvg_patch));
    return &S->p[S->n++];
}
/* Clip a convex polygon to the band s in [s0, s1] (out: up to 16 vertices). */
static inline int msvg_clip_band(const double *in, int n, double s0, double s1, double *out)
{
    double tmp[64];
    const double *src = in;
    double *dst = tmp;
    int pass, i, m, cnt = n;
    for (pass = 0; pass < 2; ++pass) {
        m = 0;
        for (i = 0; i < cnt; ++i) {
            const double *a = src + 2 * i, *b = src + 2 * ((i + 1) % cnt);
            double da = pass == 0 ? a[1] - s0 : s1 - a[1], db = pass == 0 ? b[1] - s0 : s1 - b[1];
            if (da >= 0.0 && m < 15) { dst[2 * m] = a[0]; dst[2 * m + 1] = a[1]; ++m; }
            if ((da >= 0.0) != (db >= 0.0) && m < 15) {
                double t = da / (da - db);
                dst[2 * m] = a[0] + t * (b[0] - a[0]);
                dst[2 * m + 1] = a[1] + t * (b[1] - a[1]);
                ++m;
            }
        }
        cnt = m; src = dst; dst = out;
    }
    return cnt;
}
static inline void msvg_shade(const char *hex, double f, char out[8])
{
    unsigned r = 0, g = 0, b = 0;
    sscanf(hex + 1, "%02x%02x%02x", &r, &g, &b);
    if (f > 1.0) f = 1.0;
    if (f < 0.3) f = 0.3;
    sprintf(out, "#%02x%02x%02x", (unsigned)(r * f) & 255u, (unsigned)(g * f) & 255u, (unsigned)(b * f) & 255u);
}
static inline int msvg_scene_poly(msvg_scene *S, const double *xy, int n, const char *fill, double ds, double s0, double s1)
{
    double s, band[32];
    for (s = s0; s < s1; s += ds) {
        int nb = msvg_clip_band(xy, n, s, s + ds, band), i;
        double dsum = 0.0, sm = 0.0, d, ny, nz, light;
        msvg_patch *P;
        if (nb < 3 || nb > 12) continue;
        if (!(P = msvg_scene_add(S))) return 0;
        P->n = nb;
        for (i = 0; i < nb; ++i) {
            msvg_scene_project(S, band[2 * i], band[2 * i + 1], &P->xy[2 * i], &P->xy[2 * i + 1], &d);
            dsum += d; sm += band[2 * i + 1];
        }
        P->depth = dsum / nb;
        sm /= nb;
        ny = cos(sm / S->R); nz = sin(sm / S->R); /* outward normal (0, ny, nz) */
        light = 0.55 + 0.45 * (0.7 * (ny * S->cy * S->cp + nz * S->sp) + 0.5 * nz);
        msvg_shade(fill, light, P->color);
        P->width = 0.9; P->opacity = 1.0;
    }
    return 1;
}
static inline int msvg_scene_edge(msvg_scene *S, const double *a, const double *b, const char *col, double width)
{
    int i, pieces = 16;
    for (i = 0; i < pieces; ++i) {
        double t0 = (double)i / pieces, t1 = (double)(i + 1) / pieces, d0, d1;
        msvg_patch *P = msvg_scene_add(S);
        if (!P) return 0;
        P->n = 2;
        msvg_scene_project(S, a[0] + t0 * (b[0] - a[0]), a[1] + t0 * (b[1] - a[1]), &P->xy[0], &P->xy[1], &d0);
        msvg_scene_project(S, a[0] + t1 * (b[0] - a[0]), a[1] + t1 * (b[1] - a[1]), &P->xy[2], &P->xy[3], &d1);
        P->depth = 0.5 * (d0 + d1) + 1.0; /* in front of its own surface */
        snprintf(P->color, sizeof P->color, "%s", col);
        P->width = width; P->opacity = 1.0;
    }
    return 1;
}
static inline int msvg_patch_cmp(const void *a, const void *b)
{
    double da = ((const msvg_patch *)a)->depth, db = ((const msvg_patch *)b)->depth;
    return da < db ? -1 : da > db ? 1 : 0;
}
/* Build the scene of state x (patches in projected mm). */
static inline int msvg_mft_scene(msvg_scene *S, const mft_model *M, const double *x, double yaw_deg, double pitch_deg)
{
    double X[MFT_MAX_MODULES * MFT_NODES * 2], xy[16], q4[8], ds = M->H / 48.0;
    int bits[2 * MFT_MAX_MODULES], m, j, i, n, ok = 1;
    S->n = 0; S->R = M->R;
    S->cy = cos(yaw_deg * MSVG_PI / 180.0); S->sy = sin(yaw_deg * MSVG_PI / 180.0);
    S->cp = cos(pitch_deg * MSVG_PI / 180.0); S->sp = sin(pitch_deg * MSVG_PI / 180.0);
    mft_global_nodes(M, x, X);
    mft_fold_states(M, x, bits);
    for (m = 0; m < M->N && ok; ++m) {
        int part;
        for (part = 0; part < 2; ++part) {
            n = msvg_mft_part(X, m, part, xy);
            ok = ok && msvg_scene_poly(S, xy, n, part == 0 ? MSVG_COL_EL1 : MSVG_COL_EL2, ds, -2.0, M->H + 2.0);
            for (i = 0; i < n && ok; ++i) ok = msvg_scene_edge(S, xy + 2 * i, xy + 2 * ((i + 1) % n), "#333333", 0.7);
        }
    }
    for (j = 0; j + 1 < M->N && ok; ++j) {
        const char *c = msvg_mft_circular_open(M, bits, j) ? MSVG_COL_OPEN : MSVG_COL_CLOSED;
        msvg_mft_part(X, j, 3, xy); /* B C F | G E D A: the convex hull B C G A is filled */
        q4[0] = xy[0]; q4[1] = xy[1]; q4[2] = xy[2]; q4[3] = xy[3];
        q4[4] = xy[6]; q4[5] = xy[7]; q4[6] = xy[12]; q4[7] = xy[13];
        ok = msvg_scene_poly(S, q4, 4, c, ds, -2.0, M->H + 2.0) && msvg_scene_edge(S, xy + 0, xy + 2, c, 1.6) &&
             msvg_scene_edge(S, xy + 12, xy + 6, c, 1.6);
    }
    for (m = 0; m < M->N && ok; ++m) {
        msvg_mft_part(X, m, 2, xy);
        ok = msvg_scene_edge(S, xy + 0, xy + 2, msvg_mft_helical_open(M, bits, m) ? MSVG_COL_OPEN : MSVG_COL_CLOSED, 1.8);
    }
    if (ok) ok = msvg_scene_edge(S, msvg_mft_node(X, 0, MFT_NODE_A), msvg_mft_node(X, 0, MFT_NODE_G), "#000000", 2.6);
    return ok;
}
/* Projected extent (mm) of the wrapped states, for the panel range. */
static inline int msvg_mft_cylinder_extent(const mft_model *M, const double *x, double yaw_deg, double pitch_deg,
                                           double r[4])
{
    msvg_scene S;
    int i, v;
    memset(&S, 0, sizeof S);
    if (!msvg_mft_scene(&S, M, x, yaw_deg, pitch_deg)) { free(S.p); return 0; }
    for (i = 0; i < S.n; ++i)
        for (v = 0; v < S.p[i].n; ++v) { msvg_grow(&r[0], &r[1], S.p[i].xy[2 * v]); msvg_grow(&r[2], &r[3], S.p[i].xy[2 * v + 1]); }
    free(S.p);
    return 1;
}
/* Draw the wrapped state x into panel p (data units = projected mm); adds
 * the tube axis, the end point P and a 5 mm scale bar along the axis. */
static inline int msvg_mft_cylinder(msvg_plot *p, const mft_model *M, const double *x, double yaw_deg, double pitch_deg)
{
    msvg_scene S;
    double X[MFT_MAX_MODULES * MFT_NODES * 2], P[2], u0, v0, u1, v1, d;
    int i;
    memset(&S, 0, sizeof S);
    if (!msvg_mft_scene(&S, M, x, yaw_deg, pitch_deg)) { free(S.p); return 0; }
    qsort(S.p, (size_t)S.n, sizeof(msvg_patch), msvg_patch_cmp);
    mft_global_nodes(M, x, X);
    {
        /* the tube axis itself (Y = Z = 0), dash-dot */
        double a0 = -0.5, a1 = msvg_mft_node(X, M->N - 1, MFT_NODE_B)[0] + 1.0;
        u0 = a0 * S.cy; v0 = -a0 * S.sy * S.sp; u1 = a1 * S.cy; v1 = -a1 * S.sy * S.sp;
        msvg_segment(p, u0, v0, u1, v1, msvg_solid("#888", 0.8), 0);
    }
    for (i = 0; i < S.n; ++i) {
        const msvg_patch *Q = &S.p[i];
        msvg_style s = msvg_solid(Q->color, Q->width);
        if (Q->n == 2) msvg_poly(p, Q->xy, 2, 0, s);
        else { s.fill = Q->color; s.opacity = Q->opacity; msvg_poly(p, Q->xy, Q->n, 1, s); }
    }
    msvg_mft_end_point(M, X, P);
    msvg_scene_project(&S, P[0], P[1], &u0, &v0, &d);
    d -= P[0] * S.sy * S.cp; /* depth relative to the tube axis at the same z */
    /* on the far side of the tube: an open marker */
    msvg_point(p, u0, v0, msvg_mark(d < 0.0 ? MSVG_MARK_CIRCLE : MSVG_MARK_DOT, "black", 4.0));
    msvg_label(p, u0, v0, 6, -5, 11, "start", "black", d < 0.0 ? "P (far side)" : "P");
    free(S.p);
    return 1;
}
#endif /* MFT_H_INCLUDED */

#endif /* MFT_SVG_H_INCLUDED */
