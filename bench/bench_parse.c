/* bench_parse.c - time and memory of the calibration data reader
 * (mft_cal_parse) against the size of the file.
 *
 *   cc -std=c99 -O2 -I. bench/bench_parse.c -o bench_parse -lm && ./bench_parse
 *
 * Files of 10^4, 10^5 and 10^6 one-row trials (the reader looks trials up
 * in a hash table: the time per trial stays flat) and of 10^6 rows of F,u
 * and of t,F,u,ur,theta in one trial. Memory is counted by an allocator
 * that the library calls (MFT_MALLOC / MFT_FREE): bytes held by the data
 * set after the parse and the peak during it, beside the text size. The
 * times are for comparison within one run (ratios), not absolute claims.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

typedef struct bp_count { size_t now, peak; } bp_count;
static void *bp_malloc(size_t n, void *ctx)
{
    size_t *p = (size_t *)malloc(n + sizeof(size_t) * 2);
    bp_count *c = (bp_count *)ctx;
    if (!p) return NULL;
    p[0] = n;
    if (c) { c->now += n; if (c->now > c->peak) c->peak = c->now; }
    return p + 2;
}
static void bp_free(void *q, void *ctx)
{
    size_t *p = (size_t *)q - 2;
    bp_count *c = (bp_count *)ctx;
    if (c) c->now -= p[0];
    free(p);
}
#define MFT_MALLOC(sz, ctx) bp_malloc((sz), (ctx))
#define MFT_FREE(p, ctx) bp_free((p), (ctx))
#define MFT_IMPLEMENTATION
#include "mft.h"

static char *make(long n, int kind, size_t *len)
{
    size_t cap = (size_t)n * 64 + 64, k = 0;
    char *t = (char *)malloc(cap);
    long i;
    if (!t) return NULL;
    k += (size_t)sprintf(t, kind == 0 ? "trial,specimen,t,F,u\n" : kind == 1 ? "F,u\n" : "t,F,u,ur,theta\n");
    for (i = 0; i < n; ++i) {
        if (kind == 0) k += (size_t)sprintf(t + k, "%ld,%ld,0.5,%ld.25,-0.5\n", 3 * i + 1, i % 10, i % 100);
        else if (kind == 1) k += (size_t)sprintf(t + k, "%ld.25,-0.%05ld\n", i % 100, i % 99991);
        else k += (size_t)sprintf(t + k, "%ld.5,%ld.25,-0.%05ld,0.001,1e-3\n", i, i % 100, i % 99991);
    }
    *len = k;
    return t;
}

static double run(long n, int kind, bp_count *c, int *ok)
{
    size_t len;
    char *t = make(n, kind, &len);
    mft_cal_data d;
    clock_t c0;
    double s;
    if (!t) { *ok = 0; return 0.0; }
    memset(c, 0, sizeof *c);
    c0 = clock();
    *ok = mft_cal_parse(&d, t, len, c) == MFT_OK && d.n == n;
    s = (double)(clock() - c0) / CLOCKS_PER_SEC;
    printf("  %-28s %8ld rows  %7.3f s  %6.3f us/row  text %6.1f MB  held %6.1f MB  peak %6.1f MB%s\n",
           kind == 0 ? "one-row trials (5 columns)" : kind == 1 ? "one trial, F,u" : "one trial, t,F,u,ur,theta", n, s,
           1e6 * s / (double)n, (double)len / 1e6, (double)c->now / 1e6, (double)c->peak / 1e6, *ok ? "" : "  FAILED");
    if (*ok) mft_cal_data_free(&d);
    free(t);
    return s;
}

int main(void)
{
    bp_count c;
    int ok, all = 1;
    double t4, t5, t6;
    printf("mft_cal_parse: time and memory against file size\n");
    t4 = run(10000, 0, &c, &ok); all &= ok;
    t5 = run(100000, 0, &c, &ok); all &= ok;
    t6 = run(1000000, 0, &c, &ok); all &= ok;
    printf("  time ratio 10^5/10^4 trials %.1f, 10^6/10^5 trials %.1f (10 = linear, 100 = quadratic)\n",
           t4 > 0 ? t5 / t4 : 0.0, t5 > 0 ? t6 / t5 : 0.0);
    run(1000000, 1, &c, &ok); all &= ok;
    run(1000000, 2, &c, &ok); all &= ok;
    return all ? 0 : 1;
}
