/* mft_test.h - a tiny test harness for the mft.h test suite.
 *
 * Each test file includes this header once, calls the EXPECT_* macros and
 * ends main() with `return mft_test_report();`, which prints the final line
 * "N passed, N failed" and returns nonzero if anything failed.
 *
 *   EXPECT_TRUE(cond)            cond must be true
 *   EXPECT_NEAR(a, b, tol)       |a - b| <= tol; fails on NaN/Inf in a or b
 *   EXPECT_REL(a, b, rtol, atol) |a - b| <= atol + rtol*max(|a|,|b|), fails on NaN
 *   EXPECT_EQ_INT(a, b)          integer equality
 *   EXPECT_MSG(cond, fmt, ...)   cond must be true; the printf-style message
 *                                says what was measured (printed on failure)
 *
 * Counters are static to the one translation unit that includes this file.
 * Set MFT_TEST_VERBOSE=1 in the environment to print passing checks too.
 */
#ifndef MFT_TEST_H_INCLUDED
#define MFT_TEST_H_INCLUDED

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define TC_PI 3.14159265358979323846

static int mft_test_passed_ = 0;
static int mft_test_failed_ = 0;

static inline int mft_test_verbose_(void)
{
    static int v = -1;
    if (v < 0) {
        const char *e = getenv("MFT_TEST_VERBOSE");
        v = (e && e[0] && e[0] != '0') ? 1 : 0;
    }
    return v;
}

static inline int mft_test_isfinite_(double v) { return v == v && v - v == 0.0; }

static inline void mft_test_record_(int ok, const char *file, int line, const char *what)
{
    if (ok) {
        ++mft_test_passed_;
        if (mft_test_verbose_()) printf("  ok   %s:%d: %s\n", file, line, what);
    } else {
        ++mft_test_failed_;
        printf("  FAIL %s:%d: %s\n", file, line, what);
    }
}

static inline int mft_test_near_(double a, double b, double tol, const char *file, int line,
                          const char *ea, const char *eb)
{
    int ok = mft_test_isfinite_(a) && mft_test_isfinite_(b) && fabs(a - b) <= tol;
    char buf[512];
    snprintf(buf, sizeof buf, "%s = %.12g vs %s = %.12g (|diff| %.3g, tol %.3g)", ea, a, eb, b,
             fabs(a - b), tol);
    mft_test_record_(ok, file, line, buf);
    return ok;
}

static inline int mft_test_rel_(double a, double b, double rtol, double atol, const char *file, int line,
                         const char *ea, const char *eb)
{
    double s = fabs(a) > fabs(b) ? fabs(a) : fabs(b);
    int ok = mft_test_isfinite_(a) && mft_test_isfinite_(b) && fabs(a - b) <= atol + rtol * s;
    char buf[512];
    snprintf(buf, sizeof buf, "%s = %.12g vs %s = %.12g (rel %.3g, rtol %.3g, atol %.3g)", ea, a, eb,
             b, s > 0.0 ? fabs(a - b) / s : 0.0, rtol, atol);
    mft_test_record_(ok, file, line, buf);
    return ok;
}

#define EXPECT_TRUE(c) mft_test_record_((c) ? 1 : 0, __FILE__, __LINE__, #c)
#define EXPECT_NEAR(a, b, tol) mft_test_near_((double)(a), (double)(b), (double)(tol), __FILE__, __LINE__, #a, #b)
#define EXPECT_REL(a, b, rtol, atol) \
    mft_test_rel_((double)(a), (double)(b), (double)(rtol), (double)(atol), __FILE__, __LINE__, #a, #b)
#define EXPECT_EQ_INT(a, b)                                                                       \
    do {                                                                                          \
        long mft_t_a_ = (long)(a), mft_t_b_ = (long)(b);                                          \
        char mft_t_buf_[256];                                                                     \
        snprintf(mft_t_buf_, sizeof mft_t_buf_, "%s == %s (%ld vs %ld)", #a, #b, mft_t_a_, mft_t_b_); \
        mft_test_record_(mft_t_a_ == mft_t_b_, __FILE__, __LINE__, mft_t_buf_);                   \
    } while (0)

#define EXPECT_MSG(cond, ...)                                                                     \
    do {                                                                                          \
        char mft_t_msg_[900];                                                                     \
        snprintf(mft_t_msg_, sizeof mft_t_msg_, __VA_ARGS__);                                     \
        mft_test_record_((cond) ? 1 : 0, __FILE__, __LINE__, mft_t_msg_);                         \
    } while (0)

/* Print a section header (also useful to locate failures). */
#define TEST_SECTION(name) printf("-- %s\n", name)

/* Small deterministic RNG (xorshift64*), uniform in [lo, hi). */
typedef struct mft_test_rng { unsigned long long s; } mft_test_rng;
static inline double mft_test_uniform(mft_test_rng *r, double lo, double hi)
{
    unsigned long long x = r->s;
    x ^= x >> 12; x ^= x << 25; x ^= x >> 27;
    r->s = x;
    return lo + (hi - lo) * (double)((x * 2685821657736338717ULL) >> 11) / 9007199254740992.0;
}

static inline int mft_test_report(void)
{
    printf("%d passed, %d failed\n", mft_test_passed_, mft_test_failed_);
    return mft_test_failed_ ? 1 : 0;
}

#endif /* MFT_TEST_H_INCLUDED */
