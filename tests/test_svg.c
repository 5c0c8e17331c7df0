/* test_svg.c - the examples' drawing kit (examples/mft_svg.h): tick steps,
 * data-to-pixel maps, what the curve, heat map and MFT drawings write (the
 * element and fold polygons of msvg_mft_planar at the library's node
 * positions), the progress line and mkdir -p. */
#if !defined(_WIN32) && !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L
#endif
#include <stdlib.h>
#include "mft.h"
#include "examples/mft_svg.h"
#include "tests/mft_test.h"

/* the file's text (up to cap-1 bytes) */
static size_t slurp(const char *path, char *buf, size_t cap)
{
    FILE *f = fopen(path, "r");
    size_t n = 0;
    if (f) { n = fread(buf, 1, cap - 1, f); fclose(f); }
    buf[n] = 0;
    return n;
}
static int count(const char *s, const char *w)
{
    int n = 0;
    size_t k = strlen(w);
    for (; (s = strstr(s, w)) != NULL; s += k) ++n;
    return n;
}

int main(void)
{
    static char buf[1 << 20];
    char path[512], dir[128];
    msvg g;
    msvg_plot p;
    mft_config cfg = mft_config_default();
    mft_model M;
    double x[200], X[MFT_MAX_MODULES * MFT_NODES * 2], lo, hi, xs[4] = {0, 1, NAN, 3}, ys[4] = {0, 1, 2, 3};
    double v[6] = {0, 1, 2, NAN, 4, 5};
    mft_solve_info inf;
    ex_progress pr;
    printf("test_svg (mft %s)\n", mft_version());

    TEST_SECTION("tick steps are 1, 2 or 5 times a power of ten, about `want` per range");
    EXPECT_NEAR(msvg_tick_step(0.0, 10.0, 5), 2.0, 0.0);
    EXPECT_NEAR(msvg_tick_step(0.0, 1.3, 5), 0.2, 1e-15);
    EXPECT_NEAR(msvg_tick_step(0.0, 9.13, 6), 2.0, 0.0);
    EXPECT_NEAR(msvg_tick_step(-0.007, 0.004, 5), 0.002, 1e-18);
    EXPECT_NEAR(msvg_tick_step(0.0, 1000.0, 4), 200.0, 0.0);
    lo = 0.37; hi = 9.13;
    msvg_nice_range(&lo, &hi, 6);
    EXPECT_NEAR(lo, 0.0, 0.0);
    EXPECT_NEAR(hi, 10.0, 1e-12);
    lo = 2.0; hi = 2.0; /* empty range widened */
    msvg_nice_range(&lo, &hi, 5);
    EXPECT_TRUE(lo < 2.0 && hi > 2.0);

    TEST_SECTION("data to pixels");
    /* under the build directory the runner uses (BUILD, default build) */
    snprintf(dir, sizeof dir, "%s/tests/svg_out/a/b", getenv("BUILD") && *getenv("BUILD") ? getenv("BUILD") : "build");
    EXPECT_TRUE(ex_mkdir_p(dir));
    EXPECT_TRUE(ex_mkdir_p(dir)); /* existing: fine */
    snprintf(path, sizeof path, "%s/plot.svg", dir);
    EXPECT_TRUE(msvg_open(&g, path, 400, 300));
    msvg_plot_begin(&p, &g, 50, 20, 300, 200, -1.0, 2.0, 0.0, 4.0, "x [mm]", "y [N]", "t");
    EXPECT_NEAR(msvg_X(&p, -1.0), 50.0, 1e-12);
    EXPECT_NEAR(msvg_X(&p, 2.0), 350.0, 1e-12);
    EXPECT_NEAR(msvg_Y(&p, 4.0), 20.0, 1e-12);
    EXPECT_NEAR(msvg_Y(&p, 0.0), 220.0, 1e-12);
    msvg_zero_lines(&p);
    msvg_curve(&p, xs, ys, 4, msvg_dashed("#123456", 1.0)); /* NaN splits it in two */
    msvg_legend(&p, msvg_solid("#123456", 1.0), "curve");
    msvg_plot_end(&p);
    EXPECT_TRUE(msvg_close(&g));
    slurp(path, buf, sizeof buf);
    EXPECT_EQ_INT(count(buf, "<polyline"), 2);
    EXPECT_EQ_INT(count(buf, "stroke-dasharray=\"6,4\""), 2);
    EXPECT_TRUE(strstr(buf, ">x [mm]</text>") != NULL && strstr(buf, ">y [N]</text>") != NULL);
    EXPECT_TRUE(strstr(buf, ">curve</text>") != NULL);
    EXPECT_TRUE(strstr(buf, "</svg>") != NULL);
    /* tick labels -1, -0.5, ..., 2 on x and 0, 1, ..., 4 on y (steps 0.5, 1) */
    EXPECT_TRUE(strstr(buf, ">-0.5</text>") != NULL && strstr(buf, ">1.5</text>") != NULL);
    EXPECT_TRUE(strstr(buf, ">4</text>") != NULL);

    TEST_SECTION("heat map: one cell per value, NaN cells marked");
    snprintf(path, sizeof path, "%s/heat.svg", dir);
    EXPECT_TRUE(msvg_open(&g, path, 400, 300));
    msvg_plot_begin(&p, &g, 50, 20, 300, 200, 0.0, 3.0, 0.0, 2.0, "b [-]", "C [-]", NULL);

    msvg_heatmap(&p, 3, 2, v, 0.0, 5.0, 0, NULL);
    msvg_colorbar(&p, 0.0, 5.0, 0, "u [mm]");
    msvg_plot_end(&p);
    EXPECT_TRUE(msvg_close(&g));
    slurp(path, buf, sizeof buf);
    EXPECT_EQ_INT(count(buf, ">n/c</text>"), 1);
    EXPECT_TRUE(strstr(buf, "fill=\"#440154\"") != NULL); /* the lowest value: first colour of the map */
    EXPECT_TRUE(strstr(buf, "fill=\"#fde725\"") != NULL); /* the highest */


    TEST_SECTION("the planar development: polygons at the library's nodes");
    EXPECT_EQ_INT(mft_model_init(&M, &cfg, NULL, 0), MFT_OK);
    EXPECT_EQ_INT(mft_reference(&M, MFT_CONTROL_FORCE, x, &inf), MFT_OK);
    mft_global_nodes(&M, x, X);
    snprintf(path, sizeof path, "%s/planar.svg", dir);
    EXPECT_TRUE(msvg_open(&g, path, 900, 300));
    msvg_plot_begin_equal(&p, &g, 60, 20, 20.0, -2.0, 30.0, -2.0, 8.0, "z [mm]", "s [mm]", NULL);
    msvg_mft_planar(&p, &M, x);
    msvg_plot_end(&p);
    EXPECT_TRUE(msvg_close(&g));
    slurp(path, buf, sizeof buf);
    /* 2 elements + 1 helical strip per module, 1 circular strip per interface */
    EXPECT_EQ_INT(count(buf, "<polygon"), 3 * M.N + (M.N - 1));
    {
        char want[64];
        const double *B = msvg_mft_node(X, M.N - 1, MFT_NODE_B);
        snprintf(want, sizeof want, "%.2f,%.2f", msvg_X(&p, B[0]), msvg_Y(&p, B[1]));
        EXPECT_TRUE(strstr(buf, want) != NULL); /* node B of the last module is a vertex */
    }
    EXPECT_EQ_INT(count(buf, ">SPC</text>") + count(buf, ">TPC</text>"), M.N - 1);
    EXPECT_EQ_INT(msvg_mft_open_circular(&M, x), 0);
    {
        double r[4] = {HUGE_VAL, -HUGE_VAL, HUGE_VAL, -HUGE_VAL};
        msvg_mft_extent(&M, x, 0.0, r);
        EXPECT_NEAR(r[0], 0.0, 1e-3);             /* clamped base at z = 0 */
        EXPECT_NEAR(r[1], M.N * M.l, 1e-2);       /* free end at N l */
        EXPECT_TRUE(msvg_mft_cylinder_extent(&M, x, -12.0, 28.0, r));
    }

    TEST_SECTION("progress: nothing when quiet");
    ex_progress_begin(&pr, "quiet", 10, 1);
    pr.t0 -= 10.0; /* as if 10 s had passed */
    ex_progress_step(&pr, 5);
    ex_progress_end(&pr);
    EXPECT_EQ_INT(pr.shown, 0);
    ex_progress_begin(&pr, "loud", 10, 0);
    pr.t0 -= 10.0;
    ex_progress_step(&pr, 5);
    EXPECT_EQ_INT(pr.shown, 1);
    ex_progress_end(&pr);
    return mft_test_report();
}
