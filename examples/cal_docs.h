/* cal_docs.h - the figures of a calibration report that README quotes, as
 * "key = value" lines for docs/numbers.txt. Written by `calibrate --numbers
 * FILE --tag TAG` (make docs) and recomputed by tests/test_docs.c from the
 * same data files, so a number README quotes cannot drift from what the
 * command prints. Every value written here is quoted in README.md
 * (tests/test_docs.c checks that too), so keep the list short.
 *
 *   TAG_rms     = held-out RMS before -> after, in the measured channel
 *   TAG_noise   = the noise floor estimated from the model residual
 *   TAG_ratio   = after / noise floor
 *   TAG_added   = effects added ("none")
 *   TAG_verdict = the verdict up to its colon
 *   TAG_param_NAME = value +- SD of each parameter of an added effect
 */
#ifndef CAL_DOCS_H
#define CAL_DOCS_H
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

/* append printf output at *len of buf (cap bytes, always NUL-terminated) */
static void cal_docs_put(char *buf, size_t cap, size_t *len, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;
static void cal_docs_put(char *buf, size_t cap, size_t *len, const char *fmt, ...)
{
    va_list ap;
    int n;
    if (*len >= cap) return;
    va_start(ap, fmt);
    n = vsnprintf(buf + *len, cap - *len, fmt, ap);
    va_end(ap);
    if (n > 0) *len += (size_t)n < cap - *len ? (size_t)n : cap - *len - 1;
}

/* parameter i belongs to an added effect ("friction_Ff" to friction) */
static int cal_docs_effect_param(const mft_cal_report *rep, int i)
{
    int k;
    for (k = 0; k < rep->n_added; ++k) {
        const char *e = mft_cal_effect_name(rep->effects_added[k]);
        size_t n = strlen(e);
        if (!strncmp(rep->pname[i], e, n) && rep->pname[i][n] == '_') return 1;
    }
    return 0;
}

/* the lines for one report (rc: what mft_cal_run returned) */
static size_t cal_docs_lines(const char *tag, const mft_cal_report *rep, int rc, char *buf, size_t cap)
{
    size_t len = 0;
    int i;
    const char *u = rep->rms_unit[0] ? rep->rms_unit : "mm";
    buf[0] = 0;
    if (rc != MFT_OK) {
        cal_docs_put(buf, cap, &len, "%s_failed = %.200s\n", tag, rep->msg);
        return len;
    }
    cal_docs_put(buf, cap, &len, "%s_rms = %.4g → %.4g %s\n", tag, rep->rms_before, rep->rms_after, u);
    cal_docs_put(buf, cap, &len, "%s_noise = %.4g %s\n", tag, rep->noise_floor, u);
    cal_docs_put(buf, cap, &len, "%s_ratio = %.2f×\n", tag, rep->noise_floor > 0 ? rep->rms_after / rep->noise_floor : 0.0);
    cal_docs_put(buf, cap, &len, "%s_added = ", tag);
    for (i = 0; i < rep->n_added; ++i) cal_docs_put(buf, cap, &len, "%s%s", i ? ", " : "", mft_cal_effect_name(rep->effects_added[i]));
    cal_docs_put(buf, cap, &len, "%s\n", rep->n_added ? "" : "none");
    cal_docs_put(buf, cap, &len, "%s_verdict = %.*s\n", tag, (int)strcspn(rep->verdict, ":"), rep->verdict);
    for (i = 0; i < rep->np; ++i)
        if (cal_docs_effect_param(rep, i))
            cal_docs_put(buf, cap, &len, "%s_param_%s = %s = %.4g ± %.2g\n", tag, rep->pname[i], rep->pname[i], rep->pval[i],
                         rep->psd[i]);
    return len;
}
#endif /* CAL_DOCS_H */
