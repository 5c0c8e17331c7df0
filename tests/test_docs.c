/* test_docs.c - committed numbers = what their command prints (docs/MODEL.md
 * §7, README). `make docs` writes docs/numbers.txt with build/before_after;
 * this test recomputes the cheap entries with the library as it is and
 * requires (1) docs/numbers.txt to hold the same strings, (2) README.md and
 * docs/MODEL.md to quote them where they say so, (3) README.md to carry the
 * count tables of docs/reading_counts.md verbatim (written by
 * build/reading_table under make docs). A drift in the code, or an edit of a
 * quoted number by hand, fails here. Run from the repository root (make test). */
#include "mft.h"
#include "tests/mft_test.h"
#include "tests/test_common.h"
#include "examples/cal_docs.h"

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    char *b;
    long n;
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    fseek(f, 0, SEEK_SET);
    b = (char *)malloc((size_t)n + 1);
    if (b && fread(b, 1, (size_t)n, f) != (size_t)n) { free(b); b = NULL; }
    if (b) b[n] = 0;
    fclose(f);
    return b;
}

/* value string of "key = value" in txt, into out */
static int lookup(const char *txt, const char *key, char *out, size_t cap)
{
    char pat[128];
    const char *p;
    size_t i = 0;
    snprintf(pat, sizeof pat, "\n%s = ", key);
    p = strstr(txt, pat);
    if (!p) return 0;
    p += strlen(pat);
    while (p[i] && p[i] != '\n' && i + 1 < cap) { out[i] = p[i]; ++i; }
    out[i] = 0;
    return 1;
}

static void check_key(const char *num, const char *key, const char *computed)
{
    char v[256], buf[400];
    int ok = lookup(num, key, v, sizeof v) && strcmp(v, computed) == 0;
    snprintf(buf, sizeof buf, "docs/numbers.txt %s = %s, the code gives %s", key, ok ? v : "(differs or missing)", computed);
    mft_test_record_(ok, __FILE__, __LINE__, buf);
}

static void check_quote(const char *doc, const char *docname, const char *quote)
{
    char buf[256];
    snprintf(buf, sizeof buf, "%s quotes \"%s\"", docname, quote);
    mft_test_record_(doc && strstr(doc, quote) != NULL, __FILE__, __LINE__, buf);
}

static void ramp_numbers(double hf, int chain, int conform, double out[6])
{
    mft_config c = mft_config_default();
    mft_model M;
    mft_qs_opts o;
    mft_history h;
    c.H_factor = hf;
    c.chain = chain;
    c.connector_form = conform;
    mft_model_init(&M, &c, NULL, 0);
    memset(&o, 0, sizeof o);
    o.nsteps = 32;
    o.load_end.Fz = 1.6;
    mft_history_alloc(&h, &M, MFT_CONTROL_FORCE, o.nsteps + 1);
    mft_quasistatic(&M, &o, &h, NULL);
    out[0] = mft_model_fold_length(&M);
    out[1] = 0.18 * out[0];
    out[2] = h.rec[h.count - 1].end.uz;
    out[3] = h.rec[h.count - 1].end.us;
    out[4] = h.rec[h.count - 1].end.theta;
    out[5] = M.H1;
    mft_history_free(&h);
}

/* The calibration walk-through of README: each data file under
 * examples/data/ (written by gen_data under make docs) is calibrated as the
 * command beside it in README does (build/calibrate FILES [--columns ..]
 * [--sign ..] --numbers docs/numbers.txt --tag TAG), and the lines
 * examples/cal_docs.h makes of the report must be in docs/numbers.txt. */
typedef struct cal_walk {
    const char *tag, *files[4], *columns, *sign;
} cal_walk;

static void check_calibration(const char *num)
{
    static const cal_walk W[] = {
        {"cal_force", {"examples/data/cft_force.csv", NULL, NULL, NULL}, NULL, NULL},
        {"cal_disp", {"examples/data/cft_displacement.csv", NULL, NULL, NULL}, NULL, NULL},
        {"cal_export", {"examples/data/machine_1.txt", "examples/data/machine_2.txt", "examples/data/machine_3.txt", NULL},
         "t=Time,u=Extension,F=Load", "compression-positive"},
    };
    size_t w;
    for (w = 0; w < sizeof W / sizeof W[0]; ++w) {
        mft_cal_data d;
        mft_cal_read_opts ro;
        mft_cal_opts opt = mft_cal_opts_default();
        static mft_cal_report rep;
        char lines[4096], what[300], *line, *next;
        int nf = 0, rc;
        while (nf < 4 && W[w].files[nf]) ++nf;
        memset(&ro, 0, sizeof ro);
        ro.columns = W[w].columns;
        ro.sign = W[w].sign;
        rc = mft_cal_load_files(&d, nf, W[w].files, &ro, NULL);
        snprintf(what, sizeof what, "%s read (%s)", W[w].files[0], rc ? d.msg : "ok");
        mft_test_record_(rc == MFT_OK, __FILE__, __LINE__, what);
        if (rc) continue;
        memset(&rep, 0, sizeof rep);
        rc = mft_cal_run(&d, &opt, &rep);
        mft_cal_data_free(&d);
        cal_docs_lines(W[w].tag, &rep, rc, lines, sizeof lines);
        for (line = lines; *line; line = next) {
            char key[128], *eq = strstr(line, " = ");
            next = strchr(line, '\n');
            *next++ = 0;
            if (!eq || eq - line >= (long)sizeof key) continue;
            memcpy(key, line, (size_t)(eq - line));
            key[eq - line] = 0;
            check_key(num, key, eq + 3);
        }
    }
}

/* README quotes every calibration figure of docs/numbers.txt (cal_*) */
static void check_calibration_quotes(const char *num, const char *readme)
{
    const char *p = num;
    int n = 0;
    while ((p = strstr(p, "\ncal_")) != NULL) {
        const char *eq = strstr(p, " = "), *end;
        char v[256];
        size_t len;
        p += 1;
        if (!eq) break;
        end = strchr(eq, '\n');
        len = end ? (size_t)(end - eq - 3) : strlen(eq + 3);
        if (len >= sizeof v) len = sizeof v - 1;
        memcpy(v, eq + 3, len);
        v[len] = 0;
        check_quote(readme, "README.md", v);
        ++n;
    }
    EXPECT_TRUE(n >= 15); /* the walk-through's figures are there at all */
}

int main(void)
{
    char *num = slurp("docs/numbers.txt"), *readme = slurp("README.md"), *model = slurp("docs/MODEL.md");
    char *counts = slurp("docs/reading_counts.md");
    char s[64];
    double a[6], b[6];
    printf("test_docs (mft %s)\n", mft_version());
    TEST_SECTION("docs/numbers.txt against the code (build/before_after entries recomputed)");
    EXPECT_TRUE(num != NULL && readme != NULL && model != NULL && counts != NULL);
    if (!num || !readme || !model || !counts) return mft_test_report();
    ramp_numbers(2.0, MFT_CHAIN_CLAMPED, MFT_CONFORM_DEFAULT, a);
    ramp_numbers(1.0, MFT_CHAIN_LITERAL, MFT_CONFORM_EQ15, b);
    snprintf(s, sizeof s, "%.4f", a[0]); check_key(num, "ramp_after_fold_length_mm", s);
    snprintf(s, sizeof s, "%.4f", a[1]); check_key(num, "ramp_after_uniform_snap_N", s);
    snprintf(s, sizeof s, "%.3f", a[2]); check_key(num, "ramp_after_uz_at_1p6", s);
    snprintf(s, sizeof s, "%.3f", a[3]); check_key(num, "ramp_after_us_at_1p6", s);
    snprintf(s, sizeof s, "%.3f", a[4]); check_key(num, "ramp_after_theta_at_1p6", s);
    snprintf(s, sizeof s, "%.4f", a[5]); check_key(num, "ramp_after_H1_mm", s);
    snprintf(s, sizeof s, "%.3f", b[2]); check_key(num, "ramp_before_uz_at_1p6", s);
    snprintf(s, sizeof s, "%.3f", b[3]); check_key(num, "ramp_before_us_at_1p6", s);
    snprintf(s, sizeof s, "%.4f", b[1]); check_key(num, "ramp_before_uniform_snap_N", s);
    {
        static mft_state st[512];
        mft_config c = mft_config_default();
        mft_model M;
        double kh[3] = {1.3, -1.0, 1.3}, bh[2] = {0.2, 1.3};
        int n;
        c.n_modules = 4;
        mft_law_trilinear(&c.helic_default, kh, bh);
        mft_model_init(&M, &c, NULL, 0);
        int i1b = -1;
        if (mft_sweep(&M, NULL, st, 512, &n, NULL, NULL, NULL) != MFT_OK) n = -1;
        snprintf(s, sizeof s, "%d", n); check_key(num, "s11_after_states", s);
        snprintf(s, sizeof s, "%d", mft_state_find(st, n, "1B", &i1b) == MFT_OK); check_key(num, "s11_after_has_1B", s);
    }
    TEST_SECTION("README.md and docs/MODEL.md quote those numbers");
    snprintf(s, sizeof s, "%.3f N", a[1]); check_quote(readme, "README.md", s);      /* 2.262 N */
    snprintf(s, sizeof s, "u_z = %.3f mm", a[2]); check_quote(readme, "README.md", s);
    snprintf(s, sizeof s, "u_z = %.3f mm", a[2]); check_quote(model, "docs/MODEL.md", s);
    snprintf(s, sizeof s, "%.2f mm", a[5]); check_quote(model, "docs/MODEL.md", s); /* H1 6.33 mm */
    snprintf(s, sizeof s, "%.3f N", b[1]); check_quote(model, "docs/MODEL.md", s);  /* 1.131 N */
    TEST_SECTION("calibration walk-through: docs/numbers.txt = what calibrate prints for examples/data/");
    check_calibration(num);
    TEST_SECTION("README.md quotes every calibration figure of docs/numbers.txt and carries docs/calib_sweep.md");
    check_calibration_quotes(num, readme);
    {
        char *sweep = slurp("docs/calib_sweep.md");
        const char *body = sweep ? strchr(sweep, '\n') : NULL;
        EXPECT_TRUE(sweep != NULL);
        if (sweep) check_quote(readme, "README.md", body ? body + 1 : sweep);
        free(sweep);
    }
    { /* the start of the machine export README shows, up to its units row */
        char *ex = slurp("examples/data/machine_1.txt");
        char *units = ex ? strstr(ex, "\n\"\";") : NULL;
        char *eol = units ? strchr(units + 1, '\n') : NULL;
        EXPECT_TRUE(eol != NULL);
        if (eol) { eol[1] = 0; check_quote(readme, "README.md", ex); }
        free(ex);
    }
    TEST_SECTION("README.md carries the count tables of docs/reading_counts.md verbatim");
    {
        const char *body = strchr(counts, '\n'); /* skip the generator comment */
        check_quote(readme, "README.md", body ? body + 1 : counts);
    }
    TEST_SECTION("README.md quotes the wider scan's largest single-open fraction from docs/reading_table.md");
    {
        char *table = slurp("docs/reading_table.md"), q[64];
        const char *key = "the largest single-open fraction anywhere is ", *at = table ? strstr(table, key) : NULL;
        double v = 0.0;
        EXPECT_MSG(at && sscanf(at + strlen(key), "%lf", &v) == 1, "docs/reading_table.md states the largest single-open fraction");
        snprintf(q, sizeof q, "largest fraction %.2f", v);
        check_quote(readme, "README.md", q);
        free(table);
    }
    free(num); free(readme); free(model); free(counts);
    return mft_test_report();
}
