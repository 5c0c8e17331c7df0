/* fuzz_main.h - plain-C fallback driver for the libFuzzer targets of
 * tests/fuzz/ (docs/RELIABILITY.md).
 *
 * Each target defines LLVMFuzzerTestOneInput and includes this header last.
 * Built with clang -fsanitize=fuzzer the header adds nothing (libFuzzer has
 * its own main). Built otherwise (-DMFT_FUZZ_STANDALONE) it adds a main that
 *   1. replays every file named on the command line (the committed corpus),
 *   2. then runs mutations of them (byte flips, inserts, deletes, splices,
 *      runs of random bytes, and tokens the format and the option palettes
 *      care about) until
 *      -n N executions or -t SECONDS of CPU time, whichever comes first,
 *   3. prints "fuzz NAME: E executions in S s (corpus C files)" and the
 *      harness line "N passed, 0 failed".
 * A crash (ASan/UBSan report or an abort from an oracle) stops it with a
 * nonzero exit; -o FILE saves each input before it runs (to replay a crash).
 * Only C99: files come as arguments (no directory walking). */
#ifndef MFT_FUZZ_MAIN_H
#define MFT_FUZZ_MAIN_H
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* the oracle: a broken promise is a crash the fuzzer reports */
#define FUZZ_ASSERT(c)                                                                 \
    do {                                                                               \
        if (!(c)) {                                                                    \
            fprintf(stderr, "fuzz oracle failed: %s (%s:%d)\n", #c, __FILE__, __LINE__); \
            abort();                                                                   \
        }                                                                              \
    } while (0)

#ifdef MFT_FUZZ_STANDALONE
#define FUZZ_MAX_IN 65536
static uint64_t fuzz_rng_ = 0x9E3779B97F4A7C15ULL;
static uint64_t fuzz_next_(void)
{
    fuzz_rng_ ^= fuzz_rng_ << 13;
    fuzz_rng_ ^= fuzz_rng_ >> 7;
    fuzz_rng_ ^= fuzz_rng_ << 17;
    return fuzz_rng_;
}
static size_t fuzz_below_(size_t n) { return n ? (size_t)(fuzz_next_() % n) : 0; }

static const char *const fuzz_tokens_[] = {
    "nan", "-nan", "inf", "-inf", "1e308", "-1e308", "1e-308", "0", "-0", "-1", "-66000", "2147483648",
    "9999999999", "0x1p3", "1,25", ",", "\n", "\r\n", "#", "# R: 5\n", "# folds: 0\n", "# structure: mft\n",
    "# modules: 40\n", "# control: displacement\n", "trial", "specimen", "F", "u", "\"", " ", "\t", "e", ".", "+"};

static size_t fuzz_mutate_(uint8_t *b, size_t n, size_t cap, const uint8_t *other, size_t on)
{
    int k, reps = 1 + (int)fuzz_below_(4);
    for (k = 0; k < reps; ++k) {
        switch (fuzz_below_(6)) {
        case 0: /* flip a byte */
            if (n) b[fuzz_below_(n)] ^= (uint8_t)(1u << fuzz_below_(8));
            break;
        case 1: /* random byte */
            if (n) b[fuzz_below_(n)] = (uint8_t)fuzz_next_();
            break;
        case 2: { /* delete a run */
            size_t at = fuzz_below_(n + 1), len = fuzz_below_(8) + 1;
            if (at + len > n) len = n - at;
            memmove(b + at, b + at + len, n - at - len);
            n -= len;
            break;
        }
        case 3: case 4: { /* insert a token */
            const char *t = fuzz_tokens_[fuzz_below_(sizeof fuzz_tokens_ / sizeof fuzz_tokens_[0])];
            size_t len = strlen(t), at = fuzz_below_(n + 1);
            if (n + len > cap) break;
            memmove(b + at + len, b + at, n - at);
            memcpy(b + at, t, len);
            n += len;
            break;
        }
        default: { /* splice a piece of another input */
            size_t from, len, at = fuzz_below_(n + 1);
            if (!on) break;
            from = fuzz_below_(on);
            len = fuzz_below_(on - from) + 1;
            if (n + len > cap) break;
            memmove(b + at + len, b + at, n - at);
            memcpy(b + at, other + from, len);
            n += len;
            break;
        }
        }
    }
    return n;
}

static uint8_t *fuzz_read_(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    uint8_t *b;
    if (!f) return NULL;
    b = (uint8_t *)malloc(FUZZ_MAX_IN);
    if (!b) { fclose(f); return NULL; }
    *n = fread(b, 1, FUZZ_MAX_IN, f);
    fclose(f);
    return b;
}

static const char *fuzz_save_ = NULL;
static void fuzz_run_(const uint8_t *b, size_t n)
{
    if (fuzz_save_) {
        FILE *f = fopen(fuzz_save_, "wb");
        if (f) { fwrite(b, 1, n, f); fclose(f); }
    }
    (void)LLVMFuzzerTestOneInput(b, n);
}

#ifndef FUZZ_NAME
#define FUZZ_NAME "target"
#endif
int main(int argc, char **argv)
{
    uint8_t *corpus[512], *buf;
    size_t clen[512];
    int nc = 0, i;
    long maxn = 1000, execs = 0;
    double tmax = 10.0, t0 = (double)clock() / CLOCKS_PER_SEC, el;
    for (i = 1; i < argc; ++i) {
        if (strcmp(argv[i], "-n") == 0 && i + 1 < argc) maxn = atol(argv[++i]);
        else if (strcmp(argv[i], "-t") == 0 && i + 1 < argc) tmax = atof(argv[++i]);
        else if (strcmp(argv[i], "-s") == 0 && i + 1 < argc) fuzz_rng_ ^= (uint64_t)atol(argv[++i]) * 0x2545F4914F6CDD1DULL;
        else if (strcmp(argv[i], "-o") == 0 && i + 1 < argc) fuzz_save_ = argv[++i];
        else if (nc < 512) {
            corpus[nc] = fuzz_read_(argv[i], &clen[nc]);
            if (!corpus[nc]) { fprintf(stderr, "cannot read %s\n", argv[i]); return 2; }
            ++nc;
        }
    }
    for (i = 0; i < nc; ++i) { fuzz_run_(corpus[i], clen[i]); ++execs; }
    buf = (uint8_t *)malloc(FUZZ_MAX_IN);
    if (!buf) return 2;
    while (nc > 0 && execs < maxn + nc && (double)clock() / CLOCKS_PER_SEC - t0 < tmax) {
        int a = (int)fuzz_below_((size_t)nc), b = (int)fuzz_below_((size_t)nc);
        size_t n = clen[a], k;
        memcpy(buf, corpus[a], n);
        if (fuzz_below_(8) == 0) /* one in 8: rewrite a run of random bytes (the corpus does not grow) */
            for (k = fuzz_below_(n + 1), n = n > k ? n : k; k < n && fuzz_below_(64); ++k) buf[k] = (uint8_t)fuzz_next_();
        n = fuzz_mutate_(buf, n, FUZZ_MAX_IN, corpus[b], clen[b]);
        fuzz_run_(buf, n);
        ++execs;
    }
    el = (double)clock() / CLOCKS_PER_SEC - t0;
    printf("fuzz %s: %ld executions in %.1f s (corpus %d files, %ld mutations)\n", FUZZ_NAME, execs, el, nc, execs - nc);
    for (i = 0; i < nc; ++i) free(corpus[i]);
    free(buf);
    printf("1 passed, 0 failed\n"); /* one target run; its executions are on the line above */
    return 0;
}
#endif /* MFT_FUZZ_STANDALONE */
#endif
