/* test_cal_data.c - the calibration data reader of mft.h (mft_cal_parse,
 * mft_cal_load, mft_cal_load_files): files as testing machines write them,
 * every rejection with its code, line and the field it names, a large
 * file of one-row trials, a German numeric locale, and round trips of the
 * export formats. Every file is written by this test.
 */
#include "mft.h"
#include "examples/gen_data.h"
#include "tests/mft_test.h"
#include <locale.h>
#include <time.h>

static char tmpdir[256];
static char pathbuf[8][320];

static const char *tpath(int slot, const char *name)
{
    snprintf(pathbuf[slot], sizeof pathbuf[slot], "%s/%s", tmpdir, name);
    return pathbuf[slot];
}

static int write_text(const char *path, const char *text, size_t n)
{
    FILE *fp = fopen(path, "wb");
    if (!fp) return 1;
    if (fwrite(text, 1, n, fp) != n) { fclose(fp); return 1; }
    return fclose(fp) != 0;
}

static int load_str(mft_cal_data *d, const char *text, const mft_cal_read_opts *ro)
{
    const char *p = tpath(0, "one.csv");
    if (write_text(p, text, strlen(text))) return -100;
    return mft_cal_load_ex(d, p, ro, NULL);
}

static int has_sub(const char *s, const char *sub) { return strstr(s, sub) != NULL; }

/* 1. the plain format and the machine formats, read from files */
static void test_formats(void)
{
    mft_cal_data d;
    int rc;
    /* a machine export: text preamble, "R: 2 mm" in it, quoted header, units row */
    rc = load_str(&d, "Test report\r\nMachine: UTM 5kN\r\nR: 2 mm\r\nFolds: 3\r\n"
                      "\"Time\",\"Extension\",\"Load\"\r\n\"(s)\",\"(mm)\",\"(N)\"\r\n"
                      "0.10,0.000,0.00\r\n0.20,0.012,0.05\r\n0.30,0.025,0.10\r\n", NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    if (rc == MFT_OK) {
        EXPECT_EQ_INT(d.n, 3);
        EXPECT_EQ_INT(d.ntrial, 1);
        EXPECT_EQ_INT(d.folds, 3);
        EXPECT_NEAR(d.R, 2.0, 0.0);
        EXPECT_TRUE(d.sep == ',' && !d.decimal_comma);
        EXPECT_TRUE(d.has[MFT_CAL_COL_T] && d.has[MFT_CAL_COL_U] && d.has[MFT_CAL_COL_F]);
        EXPECT_TRUE(d.col[MFT_CAL_COL_TRIAL] == NULL && d.col[MFT_CAL_COL_UR] == NULL);
        EXPECT_NEAR(d.col[MFT_CAL_COL_U][2], 0.025, 0.0);
        EXPECT_NEAR(d.col[MFT_CAL_COL_F][1], 0.05, 0.0);
        EXPECT_NEAR(d.col[MFT_CAL_COL_T][0], 0.10, 0.0);
        EXPECT_TRUE(strcmp(d.colname[MFT_CAL_COL_U], "Extension") == 0);
        mft_cal_data_free(&d);
    }
    /* semicolon-separated, decimal commas, kN and m converted, header units */
    rc = load_str(&d, "# R: 2,5 mm\n# structure: cft\n# folds: 2\n"
                      "Zeit [s];Extension [m];Standard force [kN]\n"
                      "0,5;0,001;0,002\n1,0;-0,0005;-1,5E-3\n", NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    if (rc == MFT_OK) { /* Zeit is not an alias of t: ignored */
        EXPECT_TRUE(d.sep == ';' && d.decimal_comma);
        EXPECT_NEAR(d.R, 2.5, 0.0);
        EXPECT_TRUE(!d.has[MFT_CAL_COL_T] && d.nignored == 1);
        EXPECT_NEAR(d.col[MFT_CAL_COL_U][0], 1.0, 1e-15);   /* 0,001 m = 1 mm */
        EXPECT_NEAR(d.col[MFT_CAL_COL_F][0], 2.0, 1e-15);   /* 0,002 kN = 2 N */
        EXPECT_NEAR(d.col[MFT_CAL_COL_F][1], -1.5, 1e-15);
        EXPECT_NEAR(d.unit_factor[MFT_CAL_COL_U], 1000.0, 0.0);
        mft_cal_data_free(&d);
    }
    /* tab-separated, decimal commas, units row without brackets, ms and um */
    rc = load_str(&d, "Specimen: 7\nTime\tPosition\tForce\tTemperature\nms\tum\tmN\t\xC2\xB0""C\n"
                      "100\t250,5\t1500\t21,3\n200\t500\t3000\t21,4\n", NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    if (rc == MFT_OK) {
        EXPECT_TRUE(d.sep == '\t' && d.decimal_comma);
        EXPECT_NEAR(d.col[MFT_CAL_COL_T][1], 0.2, 1e-15);
        EXPECT_NEAR(d.col[MFT_CAL_COL_U][0], 0.2505, 1e-15);
        EXPECT_NEAR(d.col[MFT_CAL_COL_F][1], 3.0, 1e-15);
        EXPECT_EQ_INT(d.nspec, 1);
        EXPECT_EQ_INT(d.spec_id[0], 7);
        EXPECT_EQ_INT(d.spec_source, MFT_CAL_SPEC_KEY);
        mft_cal_data_free(&d);
    }
    /* aliases, case-insensitive: Displacement, Crosshead, time_s, F, Sample, Trial_No */
    {
        static const char *const heads[][3] = {{"time_s", "Displacement", "Force"},
                                               {"TIME", "Crosshead", "Standard force"},
                                               {"t", "u", "F"},
                                               {"Test time", "Standard travel", "load"},
                                               {"Elapsed-time", "crosshead position", "Force_N"}};
        int i;
        for (i = 0; i < 5; ++i) {
            char buf[256];
            snprintf(buf, sizeof buf, "Sample,Trial_No,%s,%s,%s\n3,1,0.1,0.5,1.5\n3,1,0.2,0.6,1.6\n4,2,0.1,0.7,1.7\n",
                     heads[i][0], heads[i][1], heads[i][2]);
            rc = load_str(&d, buf, NULL);
            EXPECT_EQ_INT(rc, MFT_OK);
            if (rc) { printf("  alias set %d: %s\n", i, d.msg); continue; }
            EXPECT_TRUE(d.n == 3 && d.ntrial == 2 && d.nspec == 2 && d.spec_id[1] == 4);
            EXPECT_NEAR(d.col[MFT_CAL_COL_U][2], 0.7, 0.0);
            EXPECT_NEAR(d.col[MFT_CAL_COL_F][1], 1.6, 0.0);
            EXPECT_NEAR(d.col[MFT_CAL_COL_T][1], 0.2, 0.0);
            mft_cal_data_free(&d);
        }
    }
    /* comma-separated with decimal commas inside quotes */
    rc = load_str(&d, "\"Time\",\"Extension\",\"Load\"\n\"0,1\",\"0,25\",\"1,5\"\n\"0,2\",\"0,5\",\"3\"\n", NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    if (rc == MFT_OK) {
        EXPECT_TRUE(d.n == 2 && d.decimal_comma && d.sep == ',');
        EXPECT_TRUE(d.col[MFT_CAL_COL_U][0] == 0.25 && d.col[MFT_CAL_COL_F][0] == 1.5 && d.col[MFT_CAL_COL_F][1] == 3.0);
        mft_cal_data_free(&d);
    }
    /* a units row with a number in an ignored column is still a units row */
    rc = load_str(&d, "Time;Extension;Load;Gain\ns;mm;N;1\n0,1;0,2;0,3;1\n", NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    if (rc == MFT_OK) { EXPECT_TRUE(d.n == 1 && d.col[MFT_CAL_COL_F][0] == 0.3); mft_cal_data_free(&d); }
    /* a column "T" (temperature) is not time: one-letter names match exactly */
    rc = load_str(&d, "T,u,F\n20,0.1,0.2\n", NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    if (rc == MFT_OK) { EXPECT_TRUE(!d.has[MFT_CAL_COL_T]); mft_cal_data_free(&d); }
    /* the columns option: names the file's own headers */
    {
        mft_cal_read_opts ro;
        memset(&ro, 0, sizeof ro);
        ro.columns = "t=Zeit,u=Weg,F=Kraft,specimen=Probe";
        rc = load_str(&d, "Probe;Zeit;Weg;Kraft;Force\n1;0,1;0,2;0,3;9\n2;0,1;0,4;0,5;9\n", &ro);
        EXPECT_EQ_INT(rc, MFT_OK);
        if (rc == MFT_OK) { /* the Force column is not F: the option named F */
            EXPECT_TRUE(d.nspec == 2 && d.has[MFT_CAL_COL_T]);
            EXPECT_NEAR(d.col[MFT_CAL_COL_F][1], 0.5, 1e-15);
            EXPECT_NEAR(d.col[MFT_CAL_COL_U][0], 0.2, 1e-15);
            EXPECT_EQ_INT(d.nignored, 1);
            mft_cal_data_free(&d);
        }
        /* the sign option */
        memset(&ro, 0, sizeof ro);
        ro.sign = "compression-positive";
        rc = load_str(&d, "t,u,F,ur\n0.1,0.5,2,0.01\n", &ro);
        EXPECT_EQ_INT(rc, MFT_OK);
        if (rc == MFT_OK) {
            EXPECT_NEAR(d.col[MFT_CAL_COL_U][0], -0.5, 0.0);
            EXPECT_NEAR(d.col[MFT_CAL_COL_F][0], -2.0, 0.0);
            EXPECT_NEAR(d.col[MFT_CAL_COL_UR][0], 0.01, 0.0);
            mft_cal_data_free(&d);
        }
        ro.sign = "F=-1";
        rc = load_str(&d, "t,u,F\n0.1,0.5,2\n", &ro);
        EXPECT_EQ_INT(rc, MFT_OK);
        if (rc == MFT_OK) {
            EXPECT_TRUE(d.col[MFT_CAL_COL_U][0] == 0.5 && d.col[MFT_CAL_COL_F][0] == -2.0);
            mft_cal_data_free(&d);
        }
    }
    /* units after set-up values */
    rc = load_str(&d, "# structure: mft\n# modules: 3\n# l: 0,36 cm\n# beta_deg: 1.0471975511965976 rad\n"
                      "# noise_sd: 2 um\nF,u\n0,0\n", NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    if (rc == MFT_OK) {
        EXPECT_NEAR(d.l, 3.6, 1e-15);
        EXPECT_NEAR(d.beta_deg, 60.0, 1e-12);
        EXPECT_NEAR(d.noise_sd, 0.002, 1e-18);
        EXPECT_TRUE(d.structure == 1 && d.modules == 3);
        mft_cal_data_free(&d);
    }
    rc = load_str(&d, "# beta_deg: 60 deg\nF,u\n0,0\n", NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    if (rc == MFT_OK) { EXPECT_NEAR(d.beta_deg, 60.0, 1e-12); mft_cal_data_free(&d); }
    /* a file that declares its sign convention, a specimen label, Orientation, Cycle */
    {
        const char *txt = "Specimen: CFT-3\nOrientation: free_end_up\nSign: compression positive\n"
                          "\"Cycle\",\"Time\",\"Extension\",\"Load\"\n1,0.1,0.5,2\n2,0.1,0.25,1\n";
        mft_cal_read_opts ro;
        rc = load_str(&d, txt, NULL);
        EXPECT_EQ_INT(rc, MFT_OK);
        if (rc == MFT_OK) {
            EXPECT_TRUE(d.spec_id[0] == 3 && d.gravity == MFT_CAL_GRAVITY_FREE_END_UP && d.ntrial == 2);
            EXPECT_TRUE(d.col[MFT_CAL_COL_U][0] == -0.5 && d.col[MFT_CAL_COL_F][1] == -1.0);
            mft_cal_data_free(&d);
        }
        memset(&ro, 0, sizeof ro);
        ro.sign = "F=1"; /* the option wins over the file's key */
        rc = load_str(&d, txt, &ro);
        EXPECT_EQ_INT(rc, MFT_OK);
        if (rc == MFT_OK) { EXPECT_TRUE(d.col[MFT_CAL_COL_U][0] == 0.5 && d.col[MFT_CAL_COL_F][0] == 2.0); mft_cal_data_free(&d); }
    }
    /* displacement control loads */
    rc = load_str(&d, "# structure: cft\n# folds: 3\n# R: 2 mm\n# control: displacement\n"
                      "trial,specimen,t,u,F\n1,1,0.1,0.0,0.0\n1,1,0.2,-0.1,-0.02\n", NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    if (rc == MFT_OK) { EXPECT_EQ_INT(d.control, 1); EXPECT_EQ_INT(d.n, 2); mft_cal_data_free(&d); }
    /* trailing separators and quoted numbers */
    rc = load_str(&d, "\"t\";\"u\";\"F\";\n\"0,1\";\"0,2\";\"0,3\";\n", NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    if (rc == MFT_OK) { EXPECT_NEAR(d.col[MFT_CAL_COL_F][0], 0.3, 1e-15); mft_cal_data_free(&d); }
}

/* 2. several files, one per specimen, as one data set */
static void test_files(void)
{
    mft_cal_data d;
    const char *paths[3];
    mft_cal_read_opts ro;
    int rc, k;
    for (k = 0; k < 3; ++k) {
        char buf[256], name[32];
        snprintf(name, sizeof name, "spec%d.csv", k);
        snprintf(buf, sizeof buf, "R: 2 mm\nFolds: 3\n\"Time\";\"Extension\";\"Load\"\n\"s\";\"mm\";\"N\"\n"
                 "0,1;%d,5;0,1\n0,2;%d,6;0,2\n0,3;%d,7;0,3\n", k, k, k);
        paths[k] = tpath(k + 1, name);
        EXPECT_EQ_INT(write_text(paths[k], buf, strlen(buf)), 0);
    }
    rc = mft_cal_load_files(&d, 3, paths, NULL, NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    if (rc == MFT_OK) {
        EXPECT_TRUE(d.n == 9 && d.ntrial == 3 && d.nspec == 3 && d.nfiles == 3);
        EXPECT_TRUE(d.spec_id[0] == 1 && d.spec_id[1] == 2 && d.spec_id[2] == 3);
        EXPECT_TRUE(d.trial_spec[2] == 2 && d.trial_start[2] == 6 && d.trial_start[3] == 9);
        EXPECT_NEAR(d.col[MFT_CAL_COL_U][7], 2.6, 1e-15);
        EXPECT_NEAR(d.R, 2.0, 0.0);
        EXPECT_EQ_INT(d.folds, 3);
        EXPECT_NEAR(d.col[MFT_CAL_COL_SPECIMEN][4], 2.0, 0.0);
        mft_cal_data_free(&d);
    }
    /* with the sign option applied to every file */
    memset(&ro, 0, sizeof ro);
    ro.sign = "compression-positive";
    rc = mft_cal_load_files(&d, 2, paths, &ro, NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    if (rc == MFT_OK) { EXPECT_NEAR(d.col[MFT_CAL_COL_U][3], -1.5, 1e-15); mft_cal_data_free(&d); }
    /* a file with a different R is refused: file index and line named */
    {
        const char *bad = "R: 3 mm\nFolds: 3\nTime;Extension;Load\n0,1;0;0\n";
        const char *p3[3];
        p3[0] = paths[0]; p3[1] = paths[1]; p3[2] = tpath(4, "specR.csv");
        write_text(p3[2], bad, strlen(bad));
        rc = mft_cal_load_files(&d, 3, p3, NULL, NULL);
        EXPECT_EQ_INT(rc, MFT_ERR_PARSE);
        EXPECT_TRUE(d.err_file == 2 && d.err_line == 1 && has_sub(d.msg, "R"));
        printf("  R differs: file %d line %d: %s\n", d.err_file, d.err_line, d.msg);
        /* different columns */
        bad = "Time;Extension;Load;ur\n0,1;0;0;0\n";
        write_text(p3[2], bad, strlen(bad));
        rc = mft_cal_load_files(&d, 3, p3, NULL, NULL);
        EXPECT_EQ_INT(rc, MFT_ERR_PARSE);
        EXPECT_TRUE(d.err_file == 2 && d.err_line == 1 && has_sub(d.msg, "ur"));
        /* a parse error in the second file */
        bad = "Time;Extension;Load\n0,1;0;0\n0,2;0x1;0\n";
        write_text(p3[1], bad, strlen(bad));
        rc = mft_cal_load_files(&d, 3, p3, NULL, NULL);
        EXPECT_EQ_INT(rc, MFT_ERR_PARSE);
        EXPECT_TRUE(d.err_file == 1 && d.err_line == 3 && d.err_field == 2 && has_sub(d.msg, "hex"));
        /* a missing file */
        p3[1] = tpath(5, "does_not_exist.csv");
        rc = mft_cal_load_files(&d, 3, p3, NULL, NULL);
        EXPECT_EQ_INT(rc, MFT_ERR_IO);
        EXPECT_TRUE(d.err_file == 1 && has_sub(d.msg, "does_not_exist.csv"));
        rc = mft_cal_load_files(&d, 0, p3, NULL, NULL);
        EXPECT_EQ_INT(rc, MFT_ERR_ARG);
    }
}

/* 2b. a plain file and the same data as a machine writes it, one file per
 * specimen (preamble, quoted header, units row, ';', decimal commas, kN,
 * compression positive): the same numbers, bit for bit */
static void test_machine_split(void)
{
    enum { NS = 4, NT = 3, NR = 40 };
    static char plain[NS * NT * NR * 64 + 256], spec[NS][NT * NR * 64 + 512];
    const char *paths[NS];
    char *p = plain;
    mft_cal_data a, b;
    mft_cal_read_opts ro;
    int s, t, r, i, rc1, rc2, same = 0;
    unsigned long long x = 42;
    p += sprintf(p, "# structure: cft\n# folds: 3\n# R: 2\n# gravity: free_end_down\ntrial,specimen,t,F,u\n");
    for (s = 0; s < NS; ++s) {
        char *q = spec[s];
        q += sprintf(q, "Test report\r\nR: 2 mm\r\nFolds: 3\r\nGravity: free_end_down\r\n\r\n"
                        "\"Test no\";\"Time\";\"Extension\";\"Standard force\"\r\n\"\";\"s\";\"mm\";\"kN\"\r\n");
        for (t = 0; t < NT; ++t)
            for (r = 0; r < NR; ++r) {
                long Fi, ui;
                x = x * 6364136223846793005ULL + 1442695040888963407ULL;
                Fi = (long)((x >> 33) % 400000) - 100000; /* F in 1e-5 N */
                ui = (long)((x >> 13) % 2000000) - 500000; /* u in 1e-6 mm */
                p += sprintf(p, "%d,%d,%d.%02d,%s%ld.%05ld,%s%ld.%06ld\n", s * NT + t + 1, s + 1, r / 100, r % 100 + 1,
                             Fi < 0 ? "-" : "", labs(Fi) / 100000, labs(Fi) % 100000,
                             ui < 0 ? "-" : "", labs(ui) / 1000000, labs(ui) % 1000000);
                q += sprintf(q, "%d;%d,%02d;%s%ld,%06ld;%s0,%08ld\r\n", s * NT + t + 1, r / 100, r % 100 + 1,
                             ui > 0 ? "-" : "", labs(ui) / 1000000, labs(ui) % 1000000, Fi > 0 ? "-" : "", labs(Fi));
            }
        paths[s] = tpath(s + 1, s == 0 ? "m1.txt" : s == 1 ? "m2.txt" : s == 2 ? "m3.txt" : "m4.txt");
        write_text(paths[s], spec[s], strlen(spec[s]));
    }
    rc1 = load_str(&a, plain, NULL);
    memset(&ro, 0, sizeof ro);
    ro.sign = "compression-positive";
    rc2 = mft_cal_load_files(&b, NS, paths, &ro, NULL);
    EXPECT_EQ_INT(rc1, MFT_OK);
    EXPECT_EQ_INT(rc2, MFT_OK);
    if (rc2) printf("  machine split: file %d line %d: %s\n", b.err_file, b.err_line, b.msg);
    if (rc1 == MFT_OK && rc2 == MFT_OK) {
        EXPECT_TRUE(a.n == b.n && a.ntrial == b.ntrial && a.nspec == b.nspec && b.nspec == NS);
        EXPECT_TRUE(a.R == b.R && a.folds == b.folds && a.gravity == b.gravity && b.decimal_comma && b.sep == ';');
        for (i = 0; i < a.n && a.n == b.n; ++i)
            same += a.col[MFT_CAL_COL_F][i] == b.col[MFT_CAL_COL_F][i] && a.col[MFT_CAL_COL_U][i] == b.col[MFT_CAL_COL_U][i] &&
                    a.col[MFT_CAL_COL_T][i] == b.col[MFT_CAL_COL_T][i];
        EXPECT_EQ_INT(same, NS * NT * NR);
        for (i = 0; i < a.ntrial && a.ntrial == b.ntrial; ++i)
            EXPECT_TRUE(a.trial_start[i] == b.trial_start[i] && a.spec_id[a.trial_spec[i]] == b.spec_id[b.trial_spec[i]]);
        EXPECT_NEAR(b.unit_factor[MFT_CAL_COL_F], -1000.0, 0.0);
    }
    if (rc1 == MFT_OK) mft_cal_data_free(&a);
    if (rc2 == MFT_OK) mft_cal_data_free(&b);
}

/* 2c. the generator's machine exports (examples/gen_data.h) read back: the
 * same numbers as its plain CSV, for several draws of the protocol family,
 * separators, decimal commas, sign conventions and one file per trial */
static void test_generator_exports(void)
{
    int seed, total = 0, same_all = 0, nstep = 0, ndrawn = 0;
    for (seed = 1; seed <= 6; ++seed) {
        gen_family fam = gen_family_default();
        gen_protocol p;
        gen_dataset gd;
        gen_export_opts eo;
        gen_str csv = {NULL, 0, 0};
        mft_cal_data a, b;
        const char *paths[64];
        int sp, k, nf = 0, rc1, rc2, i, same = 0;
        if (gen_draw(&p, (unsigned long long)seed, &fam) || gen_run(&p, &fam, &gd)) { EXPECT_TRUE(0); continue; }
        for (i = 0; i < p.ntrial; ++i) ndrawn += p.plan[i].step > 0.0;
        memset(&eo, 0, sizeof eo);
        eo.sep = seed % 3 == 0 ? ',' : seed % 3 == 1 ? ';' : '\t';
        eo.decimal_comma = eo.sep != ',' && seed % 2 == 0;
        eo.compression_positive = seed >= 4;
        gen_write_csv(&p, &gd, &csv);
        for (sp = 0; sp < p.nspec && nf < 60; ++sp) {
            int ntr = 0, tr;
            for (tr = 0; tr < p.ntrial; ++tr) ntr += p.plan[tr].specimen == sp;
            for (k = seed == 5 ? 1 : 0; k <= (seed == 5 ? ntr : 0) && nf < 60; ++k) { /* seed 5: one file per trial */
                gen_str ex = {NULL, 0, 0};
                char name[32];
                eo.trial = k;
                if (gen_write_export(&p, &gd, sp, &eo, &ex)) { EXPECT_TRUE(0); break; }
                snprintf(name, sizeof name, "gen_%d_%d.txt", sp, k);
                snprintf(pathbuf[7], sizeof pathbuf[7], "%s/%s", tmpdir, name);
                write_text(pathbuf[7], ex.s, ex.len);
                paths[nf] = (const char *)malloc(strlen(pathbuf[7]) + 1);
                if (paths[nf]) { strcpy((char *)paths[nf], pathbuf[7]); ++nf; }
                free(ex.s);
            }
        }
        rc1 = mft_cal_parse(&a, csv.s, csv.len, NULL);
        rc2 = mft_cal_load_files(&b, nf, paths, NULL, NULL);
        EXPECT_EQ_INT(rc1, MFT_OK);
        EXPECT_EQ_INT(rc2, MFT_OK);
        if (rc2) printf("  generator seed %d: file %d line %d field %d: %s\n", seed, b.err_file, b.err_line, b.err_field, b.msg);
        if (rc1 == MFT_OK && rc2 == MFT_OK) {
            EXPECT_TRUE(a.n == b.n && a.ntrial == b.ntrial && a.nspec == b.nspec && a.R == b.R && a.folds == b.folds &&
                        a.gravity == b.gravity && a.control == b.control);
            for (i = 0; i < a.n && a.n == b.n; ++i)
                same += a.col[MFT_CAL_COL_F][i] == b.col[MFT_CAL_COL_F][i] && a.col[MFT_CAL_COL_U][i] == b.col[MFT_CAL_COL_U][i] &&
                        a.col[MFT_CAL_COL_T][i] == b.col[MFT_CAL_COL_T][i];
            EXPECT_EQ_INT(same, a.n);
            for (i = 0; i < a.ntrial && a.ntrial == b.ntrial; ++i) {
                EXPECT_TRUE(a.trial_start[i] == b.trial_start[i] && a.spec_id[a.trial_spec[i]] == b.spec_id[b.trial_spec[i]]);
                /* the command key of the CSV and of the exports: the drawn stepwise trials */
                EXPECT_TRUE(a.trial_stepwise[i] == (p.plan[i].step > 0.0) && b.trial_stepwise[i] == a.trial_stepwise[i]);
                nstep += a.trial_stepwise[i];
            }
            total += a.n;
            same_all += same;
        }
        if (rc1 == MFT_OK) mft_cal_data_free(&a);
        if (rc2 == MFT_OK) mft_cal_data_free(&b);
        for (i = 0; i < nf; ++i) free((void *)paths[i]);
        free(csv.s);
        gen_dataset_free(&gd);
    }
    printf("  generator exports: %d of %d rows identical to the plain CSV; %d stepwise trials declared (%d drawn)\n",
           same_all, total, nstep, ndrawn);
    EXPECT_TRUE(nstep > 0 && nstep == ndrawn);
}

/* the "command" key: absent or ramp, every trial a ramp; stepwise alone,
 * every trial; stepwise with trial numbers (spaces or commas), those
 * trials (of every specimen that numbers a trial so); a machine preamble
 * line; the setup option replaces the file's; several files, each its own */
static void test_command_key(void)
{
    static const char *const text[5] = {
        "trial,specimen,F,u\n1,1,0,0\n2,1,0,0\n3,1,0,0\n1,2,0,0\n",
        "# command: ramp\ntrial,specimen,F,u\n1,1,0,0\n2,1,0,0\n3,1,0,0\n1,2,0,0\n",
        "# command: stepwise\ntrial,specimen,F,u\n1,1,0,0\n2,1,0,0\n3,1,0,0\n1,2,0,0\n",
        "# Command: Stepwise 1, 3\ntrial,specimen,F,u\n1,1,0,0\n2,1,0,0\n3,1,0,0\n1,2,0,0\n",
        "Test report\nCommand: stepwise 2\n\"Specimen\";\"Cycle\";\"Load\";\"Extension\"\n1;1;0;0\n1;2;0;0\n1;3;0;0\n2;1;0;0\n"};
    static const int want[5][4] = {{0, 0, 0, 0}, {0, 0, 0, 0}, {1, 1, 1, 1}, {1, 0, 1, 1}, {0, 1, 0, 0}};
    mft_cal_read_opts ro;
    mft_cal_data d;
    const char *paths[2];
    int i, t, rc;
    for (i = 0; i < 5; ++i) {
        rc = load_str(&d, text[i], NULL);
        EXPECT_EQ_INT(rc, MFT_OK);
        if (rc) { printf("  command key case %d: %s\n", i, d.msg); continue; }
        EXPECT_EQ_INT(d.ntrial, 4);
        for (t = 0; t < 4 && d.ntrial == 4; ++t)
            EXPECT_MSG(d.trial_stepwise[t] == want[i][t], "command key case %d, trial %d: stepwise %d", i, t, d.trial_stepwise[t]);
        if (i == 3) { /* the report says what it read */
            static mft_cal_report rep;
            static char txt[8192];
            memset(&rep, 0, sizeof rep);
            (void)mft_cal_report_text(&rep, &d, txt, sizeof txt);
            EXPECT_MSG(has_sub(txt, "command: stepwise in 3 of 4 trials"), "report: '%.200s'", txt);
        }
        if (i == 0) {
            static mft_cal_report rep;
            static char txt[8192];
            memset(&rep, 0, sizeof rep);
            (void)mft_cal_report_text(&rep, &d, txt, sizeof txt);
            EXPECT_TRUE(!has_sub(txt, "command:"));
        }
        mft_cal_data_free(&d);
    }
    memset(&ro, 0, sizeof ro);
    ro.setup = "command=stepwise 3";
    rc = load_str(&d, text[2], &ro);
    EXPECT_EQ_INT(rc, MFT_OK);
    if (rc == MFT_OK) {
        EXPECT_TRUE(d.trial_stepwise[0] == 0 && d.trial_stepwise[1] == 0 && d.trial_stepwise[2] == 1 && d.trial_stepwise[3] == 0);
        mft_cal_data_free(&d);
    }
    ro.setup = "command=steps";
    rc = load_str(&d, text[0], &ro);
    EXPECT_TRUE(rc == MFT_ERR_ARG && has_sub(d.msg, "setup option") && has_sub(d.msg, "command must be ramp or stepwise"));
    write_text(tpath(1, "cmd_a.csv"), text[2], strlen(text[2]));
    write_text(tpath(2, "cmd_b.csv"), text[0], strlen(text[0]));
    paths[0] = pathbuf[1];
    paths[1] = pathbuf[2];
    rc = mft_cal_load_files(&d, 2, paths, NULL, NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    if (rc == MFT_OK) {
        EXPECT_EQ_INT(d.ntrial, 8);
        for (t = 0; t < 8 && d.ntrial == 8; ++t) EXPECT_EQ_INT(d.trial_stepwise[t], t < 4);
        mft_cal_data_free(&d);
    }
}

/* 3. every bad input: its code, line, field and what the message names */
static void test_rejections(void)
{
    struct { const char *text; const char *columns; int rc, line, field; const char *m1, *m2; } bad[] = {
        {"t,u,F\n(s),(mm),(lbf)\n0,0,0\n", NULL, MFT_ERR_PARSE, 2, 3, "unknown unit", "lbf"},
        {"Time;Extension;Load\ns;mm;lbf\n0;0;0\n", NULL, MFT_ERR_PARSE, 2, 3, "Load (F)", "N, kN"},
        {"Time,Extension (in),Load\n0,0,0\n", NULL, MFT_ERR_PARSE, 1, 2, "unknown unit", "Extension"},
        {"# R: 2 inch\nF,u\n0,0\n", NULL, MFT_ERR_PARSE, 1, 0, "unknown unit", "R"},
        {"t,u,F\n0,0,0\n0.1,0x10,0\n", NULL, MFT_ERR_PARSE, 3, 2, "hex", "column u"},
        {"t,u,F\n0,0,0\n0.1,0,inf\n", NULL, MFT_ERR_PARSE, 3, 3, "inf", "column F"},
        {"t,u,F\n0,0,0\n0.1,-NaN,1\n", NULL, MFT_ERR_PARSE, 3, 2, "nan", "column u"},
        {"# R: 2\nF,u\n0,0\n# R: 5\n0,1\n", NULL, MFT_ERR_PARSE, 4, 0, "after the data", "R"},
        {"# R: 2\nF,u\n0,0\n# operator: late comment is fine\n0,1\n", NULL, MFT_OK, 0, 0, "", ""},
        {"F,u\n0,0\n1e10,0\n", NULL, MFT_ERR_PARSE, 3, 1, "out of range", "column F"},
        {"Load;Extension\n0;0\n1;-2e9\n", NULL, MFT_ERR_PARSE, 3, 2, "out of range", "Extension (u)"},
        {"Load [kN];u\n0;0\n2e6;0\n", NULL, MFT_ERR_PARSE, 3, 1, "out of range", "Load (F)"},
        {"# R: 1e308\nF,u\n0,0\n", NULL, MFT_ERR_PARSE, 1, 0, "R", "1e6"},
        {"# noise_sd: 1e300\nF,u\n0,0\n", NULL, MFT_ERR_PARSE, 1, 0, "noise_sd", "1e6"},
        {"t;u;F\n0,1;0,2;0,3\n0.2;0,2;0,3\n", NULL, MFT_ERR_PARSE, 3, 1, "decimal point", "column t"},
        {"t;u;F\n0.1;0.2;0.3\n0,2;0,2;0,3\n", NULL, MFT_ERR_PARSE, 3, 1, "decimal comma", "column t"},
        {"t;u;F\n0;1.234,5;0\n", NULL, MFT_ERR_PARSE, 2, 2, "both", "column u"},
        {"t,u,F\n0,1,25,0\n", NULL, MFT_ERR_PARSE, 2, 4, "too many fields", "expected 3"},
        {"Time,Force,Load,u\n0,0,0,0\n", NULL, MFT_ERR_PARSE, 1, 3, "duplicate column", "Load read as F"},
        {"\"Time\",\"Load,u\n0,0,0\n", NULL, MFT_ERR_PARSE, 1, 0, "unterminated quote", ""},
        {"F,u\n0,0\n1,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,2\n", NULL, MFT_ERR_PARSE, 3, 0, "more than 64 fields", ""},
        {"Kraft,Weg\n0,0\n", NULL, MFT_ERR_PARSE, 1, 0, "header must name the columns F and u", "Kraft,Weg"},
        {"Report\n0,0\n", NULL, MFT_ERR_PARSE, 2, 0, "data row before a header", ""},
        {"Zeit,Weg,Kraft\n0,0,0\n", "u=Weg,F=Load", MFT_ERR_PARSE, 1, 0, "header", "Zeit,Weg,Kraft"},
        {"Zeit,Weg,Kraft\n0,0,0\n", "u=Weg,F=Kraft,t=Time", MFT_ERR_PARSE, 1, 0, "columns option", "Time"},
        {"F,u\n", "x=Weg", MFT_ERR_ARG, 0, 0, "columns option", "x=Weg"},
        {"F,u\n", "u", MFT_ERR_ARG, 0, 0, "columns option", "COLUMN=NAME"},
        {"F,u\n", "u=A,u=B", MFT_ERR_ARG, 0, 0, "columns option", "twice"},
        {"F,u\n0,0\n,1\n", NULL, MFT_ERR_PARSE, 3, 1, "empty field", "column F"},
        {"trial,F,u\n1,0,0\n2,0,0\n1,0,0\n", NULL, MFT_ERR_PARSE, 4, 0, "contiguous", "trial 1"},
        {"trial,F,u\n1.5,0,0\n", NULL, MFT_ERR_PARSE, 2, 1, "integer", "column trial"},
        {"# control: sideways\nF,u\n0,0\n", NULL, MFT_ERR_PARSE, 1, 0, "control", "force or displacement"},
        {"# specimen: 2.5\nF,u\n0,0\n", NULL, MFT_ERR_PARSE, 1, 0, "integer", "specimen"},
        {"Specimen: CFT\nF,u\n0,0\n", NULL, MFT_ERR_PARSE, 1, 0, "integer", "Specimen"},
        {"Sign: sideways\nF,u\n0,0\n", NULL, MFT_ERR_PARSE, 1, 0, "sign must be", "compression positive"},
        {"# command: staircase\nF,u\n0,0\n", NULL, MFT_ERR_PARSE, 1, 0, "command must be ramp or stepwise", "command"},
        {"# command: stepwise two\nF,u\n0,0\n", NULL, MFT_ERR_PARSE, 1, 0, "trial numbers", "command"},
        {"# command: stepwise 2.5\nF,u\n0,0\n", NULL, MFT_ERR_PARSE, 1, 0, "command must be", "command"},
        {"# command: stepwise2\nF,u\n0,0\n", NULL, MFT_ERR_PARSE, 1, 0, "command must be", "command"},
        {"# R: 2\n# command: stepwise 7\ntrial,F,u\n1,0,0\n2,0,0\n", NULL, MFT_ERR_PARSE, 2, 0, "names a trial number", "command: trial 7"},
        {"# command: ramp\nCommand: stepwise\nF,u\n0,0\n", NULL, MFT_ERR_PARSE, 2, 0, "duplicate key", "Command"},
        {"Specimen: 1\nCommand: stepwise 1\n\"Cycle\";\"Load\";\"Extension\"\n1;0;0\n2;0;0\nSpecimen: 2\nCommand: stepwise 2\n\"Cycle\";\"Load\";\"Extension\"\n1;0;0\n",
         NULL, MFT_ERR_PARSE, 7, 0, "changes the value", "command"},
        {"Specimen: 1\nCommand: stepwise 1\n\"Cycle\";\"Load\";\"Extension\"\n1;0;0\n2;0;0\nSpecimen: 2\nCommand: stepwise 1\n\"Cycle\";\"Load\";\"Extension\"\n1;0;0\n",
         NULL, MFT_OK, 0, 0, "", ""},
        {"F,u\n", "u=A", MFT_ERR_PARSE, 1, 0, "header must name", "F,u"},
    };
    int i, n = (int)(sizeof bad / sizeof bad[0]);
    for (i = 0; i < n; ++i) {
        mft_cal_data d;
        mft_cal_read_opts ro;
        int rc, ok;
        memset(&ro, 0, sizeof ro);
        ro.columns = bad[i].columns;
        rc = load_str(&d, bad[i].text, &ro);
        if (bad[i].rc == MFT_OK) {
            EXPECT_EQ_INT(rc, MFT_OK);
            if (rc == MFT_OK) mft_cal_data_free(&d);
            continue;
        }
        ok = rc == bad[i].rc && d.err_line == bad[i].line && d.err_field == bad[i].field &&
             has_sub(d.msg, bad[i].m1) && has_sub(d.msg, bad[i].m2) && d.n == 0 && d.mem_d == NULL;
        if (rc == MFT_ERR_PARSE) ok = ok && d.err_line >= 1;
        if (!ok)
            printf("  case %d: rc %d (want %d) line %d (want %d) field %d (want %d) msg '%s'\n", i, rc,
                   bad[i].rc, d.err_line, bad[i].line, d.err_field, bad[i].field, d.msg);
        EXPECT_TRUE(ok);
        if (rc == MFT_OK) mft_cal_data_free(&d);
    }
    {
        mft_cal_data d;
        static const char u16[] = "\xFF\xFE" "F\0,\0u\0\n\0";
        int rc = mft_cal_parse(&d, u16, sizeof u16 - 1, NULL);
        EXPECT_EQ_INT(rc, MFT_ERR_PARSE);
        EXPECT_TRUE(d.err_line == 1 && has_sub(d.msg, "UTF-16"));
    }
    /* loading a directory or a missing file: a clear error, no huge allocation */
    {
        mft_cal_data d;
        int rc = mft_cal_load(&d, tmpdir, NULL);
        EXPECT_EQ_INT(rc, MFT_ERR_IO);
        EXPECT_TRUE(has_sub(d.msg, "directory"));
        printf("  directory: %s\n", d.msg);
        rc = mft_cal_load(&d, tpath(6, "missing.csv"), NULL);
        EXPECT_EQ_INT(rc, MFT_ERR_IO);
        EXPECT_TRUE(has_sub(d.msg, "cannot open") && has_sub(d.msg, "missing.csv"));
        rc = mft_cal_load(&d, NULL, NULL);
        EXPECT_EQ_INT(rc, MFT_ERR_ARG);
        rc = mft_cal_parse(&d, NULL, 5, NULL);
        EXPECT_EQ_INT(rc, MFT_ERR_ARG);
        EXPECT_EQ_INT(mft_cal_parse(NULL, "F,u\n0,0\n", 8, NULL), MFT_ERR_ARG);
    }
}

/* 4. the number reader: %.17g text of random doubles read back */
static void test_numbers(void)
{
    unsigned long long r = 88172645463325252ULL;
    int i, exact = 0, within = 0, n = 20000;
    char buf[64];
    for (i = 0; i < n; ++i) {
        double x, y = 0.0, m;
        int e;
        mft_cal_data d;
        char text[128];
        r ^= r << 13; r ^= r >> 7; r ^= r << 17;
        m = (double)(r >> 11) / 9007199254740992.0;
        e = i % 4 == 3 ? (int)((r >> 3) % 49) - 40 : (int)((r >> 3) % 13) - 6; /* |x| < 1e9: the column limit */
        x = (m - 0.5) * pow(10.0, e);
        snprintf(buf, sizeof buf, i % 2 ? "%.17g" : "%.6g", x);
        if (i % 2 == 0) x = atof(buf); /* short decimal text: must be exact */
        snprintf(text, sizeof text, "F,u\n0,%s\n", buf);
        if (mft_cal_parse(&d, text, strlen(text), NULL) == MFT_OK) {
            y = d.col[MFT_CAL_COL_U][0];
            mft_cal_data_free(&d);
        }
        if (y == x) ++exact;
        if (fabs(y - x) <= 2.3e-16 * fabs(x)) ++within;
        else if (within + 5 > i) printf("  number %s read as %.17g\n", buf, y);
    }
    printf("  numbers: %d of %d read back exactly (%d within 1 ulp)\n", exact, n, within);
    EXPECT_EQ_INT(within, n);
    EXPECT_EQ_INT(exact, n); /* correctly rounded: every %.17g text is the double it came from */
}

/* 5. 10^5 one-row trials (linear time: no timed assertion) */
static void test_many_trials(void)
{
    int ntr = 100000, i, rc;
    size_t cap = (size_t)ntr * 40 + 64, len = 0;
    char *text = (char *)malloc(cap);
    mft_cal_data d;
    clock_t c0;
    if (!text) { EXPECT_TRUE(0); return; }
    len += (size_t)snprintf(text + len, cap - len, "trial,specimen,t,F,u\n");
    for (i = 0; i < ntr; ++i)
        len += (size_t)snprintf(text + len, cap - len, "%d,%d,0.5,%d.25,-0.5\n", 7 * i + 3, i % 10, i % 100);
    c0 = clock();
    rc = mft_cal_parse(&d, text, len, NULL);
    printf("  %d one-row trials: %.3f s\n", ntr, (double)(clock() - c0) / CLOCKS_PER_SEC);
    EXPECT_EQ_INT(rc, MFT_OK);
    if (rc == MFT_OK) {
        EXPECT_TRUE(d.n == ntr && d.ntrial == ntr && d.nspec == 10);
        EXPECT_TRUE(d.trial_id[ntr - 1] == 7 * (ntr - 1) + 3 && d.trial_start[ntr] == ntr);
        EXPECT_TRUE(d.spec_id[d.trial_spec[12345]] == 5);
        EXPECT_NEAR(d.col[MFT_CAL_COL_F][ntr - 1], 99.25, 0.0);
        mft_cal_data_free(&d);
    }
    /* a repeated trial far apart is still found */
    len += (size_t)snprintf(text + len, cap - len, "3,0,0.5,0,0\n");
    rc = mft_cal_parse(&d, text, len, NULL);
    EXPECT_EQ_INT(rc, MFT_ERR_PARSE);
    EXPECT_EQ_INT(d.err_line, ntr + 2);
    free(text);
}

/* 6. a German numeric locale: the file format stays "C" */
static void test_locale(void)
{
    const char *text = "# R: 2.5\n# folds: 3\nt,F,u\n0.5,1.25,-0.125\n";
    mft_cal_data d;
    int rc;
    if (!setlocale(LC_NUMERIC, "de_DE.UTF-8") && !setlocale(LC_NUMERIC, "de_DE.utf8")) {
        printf("  skipped: locale de_DE.UTF-8 not installed (localedef -i de_DE -f UTF-8 de_DE.UTF-8)\n");
        return;
    }
    {
        char buf[16];
        snprintf(buf, sizeof buf, "%.2f", 1.25);
        printf("  de_DE locale active: printf writes %s\n", buf);
    }
    rc = mft_cal_parse(&d, text, strlen(text), NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    if (rc == MFT_OK) {
        EXPECT_NEAR(d.R, 2.5, 0.0);
        EXPECT_NEAR(d.col[MFT_CAL_COL_F][0], 1.25, 0.0);
        EXPECT_NEAR(d.col[MFT_CAL_COL_U][0], -0.125, 0.0);
        mft_cal_data_free(&d);
    }
    /* semicolon + decimal comma under the same locale */
    text = "t;F;u\n0,5;1,25;-0,125\n";
    rc = mft_cal_parse(&d, text, strlen(text), NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    if (rc == MFT_OK) { EXPECT_NEAR(d.col[MFT_CAL_COL_F][0], 1.25, 0.0); mft_cal_data_free(&d); }
    setlocale(LC_NUMERIC, "C");
}

/* 7. round trips: one data set written in each export format, read back */
static void put_num(char **p, double x, int comma)
{
    char *s = *p;
    int n = sprintf(s, "%.17g", x), i;
    if (comma)
        for (i = 0; i < n; ++i)
            if (s[i] == '.') s[i] = ',';
    *p = s + n;
}

static void test_round_trip(void)
{
    enum { NS = 3, NT = 2, NR = 50 };
    static const char *const hdr[3][5] = {
        {"trial,specimen,t,F,u\n", ",", "", "", ""},
        {"Test report\nR: 2 mm\n\"Trial\";\"Sample\";\"Time\";\"Load\";\"Extension\"\n\"\";\"\";\"(s)\";\"(kN)\";\"(m)\"\n", ";", "kN", "m", "1"},
        {"# R: 2 mm\nRun\tSpecimen\tTime [ms]\tForce [N]\tDisplacement [mm]\n", "\t", "ms", "", "1"}};
    int fmt;
    double t[NS * NT * NR], F[NS * NT * NR], u[NS * NT * NR];
    int i, n = NS * NT * NR;
    unsigned long long r = 12345;
    for (i = 0; i < n; ++i) {
        r = r * 6364136223846793005ULL + 1442695040888963407ULL;
        t[i] = 0.01 * (i % NR + 1) + (double)(r >> 40) * 1e-12;
        F[i] = ((double)(r >> 11) / 9007199254740992.0 - 0.3) * 4.0;
        u[i] = F[i] * 0.7 - 0.01 * (double)(i % 7);
    }
    for (fmt = 0; fmt < 3; ++fmt) {
        char *text = (char *)malloc((size_t)n * 120 + 512), *p = text;
        char sep = hdr[fmt][1][0];
        int comma = fmt > 0;
        double ft = fmt == 2 ? 1e3 : 1.0, fF = fmt == 1 ? 1e-3 : 1.0, fu = fmt == 1 ? 1e-3 : 1.0;
        mft_cal_data d;
        int rc, worst = 0;
        double err = 0.0;
        p += sprintf(p, "%s", hdr[fmt][0]);
        for (i = 0; i < n; ++i) {
            int tr = i / NR, sp = tr / NT;
            p += sprintf(p, "%d%c%d%c", tr + 1, sep, sp + 11, sep);
            put_num(&p, t[i] * ft, comma); *p++ = sep;
            put_num(&p, F[i] * fF, comma); *p++ = sep;
            put_num(&p, u[i] * fu, comma); *p++ = '\n';
        }
        *p = '\0';
        rc = load_str(&d, text, NULL);
        EXPECT_EQ_INT(rc, MFT_OK);
        if (rc == MFT_OK) {
            EXPECT_TRUE(d.n == n && d.ntrial == NS * NT && d.nspec == NS && d.spec_id[2] == 13);
            EXPECT_TRUE(d.decimal_comma == comma && d.sep == sep);
            for (i = 0; i < n; ++i) {
                double e1 = fabs(d.col[MFT_CAL_COL_T][i] - t[i]) / fabs(t[i]);
                double e2 = fabs(d.col[MFT_CAL_COL_F][i] - F[i]) / (fabs(F[i]) + 1e-300);
                double e3 = fabs(d.col[MFT_CAL_COL_U][i] - u[i]) / (fabs(u[i]) + 1e-300);
                double e = e1 > e2 ? e1 : e2;
                if (e3 > e) e = e3;
                if (e > err) { err = e; worst = i; }
            }
            printf("  round trip format %d: worst relative error %.3g (row %d)\n", fmt, err, worst);
            EXPECT_TRUE(err <= 6e-16); /* unit conversion adds one rounding */
            mft_cal_data_free(&d);
        } else
            printf("  format %d: line %d: %s\n", fmt, d.err_line, d.msg);
        free(text);
    }
}

/* 8. mutated machine exports: every rejection names a line inside the file */
static void test_fuzz(void)
{
    const char *seed = "Report\nR: 2 mm\n\"Time\";\"Extension\";\"Load\"\n\"(s)\";\"(mm)\";\"(N)\"\n"
                       "0,1;0,0;0,0\n0,2;0,01;0,05\n# note: end\n";
    char buf[400];
    unsigned long long r = 7;
    int it, bad = 0, ok = 0;
    size_t n0 = strlen(seed);
    static const char pick[] = ",;:#\n\t\" -.e0123456789()xinfNkmuFt";
    for (it = 0; it < 20000; ++it) {
        mft_cal_data d;
        size_t n = n0, k, lines = 1;
        int rc, m;
        memcpy(buf, seed, n0);
        for (m = 0; m < 1 + it % 5; ++m) {
            size_t at;
            char ch;
            r ^= r << 13; r ^= r >> 7; r ^= r << 17;
            at = (size_t)(r % n);
            ch = (r >> 20) % 3 ? pick[(r >> 24) % (sizeof pick - 1)] : (char)((r >> 32) & 0x7f);
            if ((r >> 40) % 3 == 0) buf[at] = ch;
            else if ((r >> 40) % 3 == 1 && n + 1 < sizeof buf) { memmove(buf + at + 1, buf + at, n - at); buf[at] = ch; ++n; }
            else if (n > 1) { memmove(buf + at, buf + at + 1, n - at - 1); --n; }
        }
        for (k = 0; k < n; ++k) lines += buf[k] == '\n';
        rc = mft_cal_parse(&d, buf, n, NULL);
        if (rc == MFT_OK) {
            ++ok;
            for (k = 0; k < (size_t)d.n; ++k)
                if (!(fabs(d.col[MFT_CAL_COL_U][k]) <= 1e9) || !(fabs(d.col[MFT_CAL_COL_F][k]) <= 1e9)) ++bad;
            if (d.trial_start[d.ntrial] != d.n) ++bad;
            mft_cal_data_free(&d);
        } else if (rc != MFT_ERR_PARSE || d.err_line < 1 || (size_t)d.err_line > lines || !d.msg[0]) {
            if (bad < 3) printf("  fuzz: rc %d line %d of %d: %s\n", rc, d.err_line, (int)lines, d.msg);
            ++bad;
        }
    }
    printf("  fuzz: %d accepted, %d rejected, %d bad\n", ok, 20000 - ok, bad);
    EXPECT_EQ_INT(bad, 0);
    EXPECT_TRUE(ok > 100 && ok < 20000);
}

/* 10. exports as lab machines write them beyond one block of one trial:
 * trials whose time restarts (no trial column), trial numbers restarting
 * per specimen, blocks that repeat the header with a "Specimen:" line,
 * Latin-1 micro and degree signs, the control and diameter keys machines
 * use, and the setup option for keys a file lacks */
static void test_lab_exports(void)
{
    mft_cal_data d;
    mft_cal_read_opts ro;
    int rc;
    memset(&ro, 0, sizeof ro);
    /* one file, three trials one after the other, t restarting each time */
    rc = load_str(&d, "R: 2 mm\nFolds: 3\n\"Time\";\"Extension\";\"Load\"\n\"s\";\"mm\";\"N\"\n"
                      "0,1;0,01;0,1\n0,2;0,02;0,2\n0,3;0,03;0,3\n0,1;0,5;-0,1\n0,2;0,4;-0,2\n0,05;0,7;1,5\n", NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    if (rc == MFT_OK) {
        EXPECT_EQ_INT(d.n, 6);
        EXPECT_EQ_INT(d.ntrial, 3);
        EXPECT_TRUE(d.trial_start[1] == 3 && d.trial_start[2] == 5 && d.trial_start[3] == 6);
        EXPECT_NEAR(d.col[MFT_CAL_COL_U][3], 0.5, 0.0);
        EXPECT_NEAR(d.col[MFT_CAL_COL_F][4], -0.2, 0.0);
        EXPECT_NEAR(d.col[MFT_CAL_COL_T][5], 0.05, 0.0);
        mft_cal_data_free(&d);
    }
    /* a t that falls back but not to the trial's start is still an error, with both times */
    rc = load_str(&d, "F,u,t\n0,0,0.1\n0,0,0.3\n0,0,0.2\n", NULL);
    EXPECT_EQ_INT(rc, MFT_ERR_PARSE);
    EXPECT_TRUE(d.err_line == 4 && has_sub(d.msg, "t must increase") && has_sub(d.msg, "0.2 after 0.3"));
    /* trial numbers that restart with each specimen: (specimen, trial) is the trial */
    rc = load_str(&d, "# R: 2\n# folds: 3\nSpecimen,Cycle,Time,Extension,Load\n1,1,0.1,0.01,0.1\n1,1,0.2,0.02,0.2\n"
                      "1,2,0.1,0.03,0.3\n2,1,0.1,0.04,0.4\n2,1,0.2,0.05,0.5\n2,2,0.1,0.06,0.6\n", NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    if (rc == MFT_OK) {
        EXPECT_EQ_INT(d.ntrial, 4);
        EXPECT_EQ_INT(d.nspec, 2);
        EXPECT_TRUE(d.trial_id[2] == 1 && d.spec_id[d.trial_spec[2]] == 2 && d.trial_start[2] == 3);
        EXPECT_TRUE(d.trial_id[3] == 2 && d.spec_id[d.trial_spec[3]] == 2);
        EXPECT_NEAR(d.col[MFT_CAL_COL_F][5], 0.6, 0.0);
        mft_cal_data_free(&d);
    }
    /* ... but a trial of one specimen coming back after another is not contiguous */
    rc = load_str(&d, "Specimen,Cycle,F,u\n1,1,0,0\n2,1,0,0\n1,1,0,0\n", NULL);
    EXPECT_EQ_INT(rc, MFT_ERR_PARSE);
    EXPECT_TRUE(d.err_line == 4 && has_sub(d.msg, "contiguous") && has_sub(d.msg, "trial 1 of specimen 1"));
    /* blocks: each specimen with its preamble lines and the header (and units row) again */
    rc = load_str(&d, "Test report\r\nR: 2 mm\r\nFolds: 3\r\nSpecimen: CFT-1\r\n\"Time\";\"Extension\";\"Load\"\r\n"
                      "\"s\";\"mm\";\"kN\"\r\n0,1;0,01;0,0001\r\n0,2;0,02;0,0002\r\n\r\n"
                      "Specimen: CFT-2\r\nR: 2,0 mm\r\nOperator: N.N.\r\n\"Time\";\"Extension\";\"Load\"\r\n"
                      "\"s\";\"mm\";\"kN\"\r\n0,1;0,03;0,0003\r\n0,2;0,04;0,0004\r\n", NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    if (rc == MFT_OK) {
        EXPECT_EQ_INT(d.n, 4);
        EXPECT_EQ_INT(d.ntrial, 2);
        EXPECT_EQ_INT(d.nspec, 2);
        EXPECT_TRUE(d.spec_id[d.trial_spec[0]] == 1 && d.spec_id[d.trial_spec[1]] == 2);
        EXPECT_NEAR(d.col[MFT_CAL_COL_F][2], 0.3, 1e-15); /* kN of the units row, in every block */
        EXPECT_NEAR(d.col[MFT_CAL_COL_U][3], 0.04, 0.0);
        EXPECT_TRUE(d.nignored >= 1);
        mft_cal_data_free(&d);
    }
    /* a block that changes a set-up value is refused, naming the key */
    rc = load_str(&d, "R: 2 mm\nFolds: 3\nTime,Extension,Load\n0.1,0,0\nSpecimen: 2\nR: 3 mm\nTime,Extension,Load\n"
                      "0.1,0,0\n", NULL);
    EXPECT_EQ_INT(rc, MFT_ERR_PARSE);
    EXPECT_TRUE(d.err_line == 6 && has_sub(d.msg, "changes the value") && has_sub(d.msg, ": R"));
    /* a footer line: named as text among the data rows */
    rc = load_str(&d, "R: 2 mm\nTime,Extension,Load\n0.1,0,0\n0.2,0,0\nEnd of data\n", NULL);
    EXPECT_EQ_INT(rc, MFT_ERR_PARSE);
    EXPECT_TRUE(d.err_line == 5 && has_sub(d.msg, "text among the data rows") && has_sub(d.msg, "End of data"));
    /* tab-separated with an empty first field: the units row of a trial column, a row without a label */
    ro.columns = "trial=Segment,t=Running Time,u=Axial Displacement,F=Axial Force";
    rc = load_str(&d, "R: 2 mm\nSegment\tRunning Time\tAxial Displacement\tAxial Force\n\tms\tum\tkN\n"
                      "1\t100\t250\t0,002\n\t200\t500\t0,003\n", &ro);
    EXPECT_EQ_INT(rc, MFT_ERR_PARSE); /* the empty first field stays field 1 */
    EXPECT_TRUE(d.err_line == 5 && d.err_field == 1 && has_sub(d.msg, "empty field") && has_sub(d.msg, "Segment"));
    rc = load_str(&d, "R: 2 mm\nSegment\tRunning Time\tAxial Displacement\tAxial Force\n\tms\tum\tkN\n"
                      "1\t100\t250\t0,002\n1\t200\t500\t0,003\n", &ro);
    EXPECT_EQ_INT(rc, MFT_OK);
    if (rc == MFT_OK) {
        EXPECT_NEAR(d.col[MFT_CAL_COL_T][1], 0.2, 1e-16);
        EXPECT_NEAR(d.col[MFT_CAL_COL_U][1], 0.5, 1e-16);
        EXPECT_NEAR(d.col[MFT_CAL_COL_F][1], 3.0, 1e-15);
        mft_cal_data_free(&d);
    }
    ro.columns = NULL;
    /* a spreadsheet's padding: empty fields after the last column, in any number */
    rc = load_str(&d, "R:;2 mm;;;\nFolds:;3;;;\nTime;Extension;Load;;\ns;mm;kN;;\n0,1;0,01;0,1;;\n0,2;0,02;0,2;;;\n"
                      "0,3;0,03;0,3\n", NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    if (rc == MFT_OK) {
        EXPECT_TRUE(d.n == 3 && d.folds == 3 && d.R == 2.0);
        EXPECT_NEAR(d.col[MFT_CAL_COL_F][2], 300.0, 1e-12);
        mft_cal_data_free(&d);
    }
    /* units after a slash (Time/s, Load/kN); "Load/Unload" is a name, not a unit */
    rc = load_str(&d, "Time/ms,Load/Unload,Extension / um,Load/kN\n100,7,250,0.002\n", NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    if (rc == MFT_OK) {
        EXPECT_NEAR(d.col[MFT_CAL_COL_T][0], 0.1, 1e-16);
        EXPECT_NEAR(d.col[MFT_CAL_COL_U][0], 0.25, 1e-16);
        EXPECT_NEAR(d.col[MFT_CAL_COL_F][0], 2.0, 1e-15);
        EXPECT_TRUE(d.nignored == 1 && strcmp(d.colname[MFT_CAL_COL_F], "Load") == 0);
        mft_cal_data_free(&d);
    }
    /* Latin-1 (Windows-1252) micro and degree signs in the units */
    rc = load_str(&d, "R: 2 mm\nTime [s]\tCrosshead [\xB5m]\tForce [N]\tSlope [\xB0]\n0,1\t10\t0,1\t90\n", NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    if (rc == MFT_OK) {
        EXPECT_NEAR(d.col[MFT_CAL_COL_U][0], 0.01, 1e-17);
        EXPECT_NEAR(d.col[MFT_CAL_COL_THETA][0], 2.0 * atan(1.0), 1e-15);
        mft_cal_data_free(&d);
    }
    /* the words machines use: "Control mode: Position", a diameter, "Number of folds" */
    rc = load_str(&d, "Control mode: Position\nDiameter: 5 mm\nNumber of folds: 4\nTime,Extension,Load\n0.1,0,0\n", NULL);
    EXPECT_EQ_INT(rc, MFT_OK);
    if (rc == MFT_OK) {
        EXPECT_TRUE(d.control == 1 && d.folds == 4);
        EXPECT_NEAR(d.R, 2.5, 0.0);
        mft_cal_data_free(&d);
    }
    rc = load_str(&d, "Control mode: Stroke control\nR: 2\nTime,Extension,Load\n0.1,0,0\n", NULL);
    EXPECT_TRUE(rc == MFT_OK && d.control == 1);
    if (rc == MFT_OK) mft_cal_data_free(&d);
    /* the setup option: keys the file lacks, and a value that wins over the file's */
    ro.setup = "folds=5, R=1,5 mm";
    rc = load_str(&d, "Control: force\nTime,Extension,Load\n0.1,0,0\n", &ro);
    EXPECT_EQ_INT(rc, MFT_ERR_ARG); /* ',' separates the pairs: "5 mm" is no pair */
    EXPECT_TRUE(has_sub(d.msg, "setup option") && has_sub(d.msg, "5 mm"));
    ro.setup = "folds=5; R=1500 um; control=displacement";
    rc = load_str(&d, "Control: force\nFolds: 3\nTime,Extension,Load\n0.1,0,0\n", &ro);
    EXPECT_EQ_INT(rc, MFT_OK);
    if (rc == MFT_OK) {
        EXPECT_TRUE(d.folds == 5 && d.control == 1);
        EXPECT_NEAR(d.R, 1.5, 1e-15);
        mft_cal_data_free(&d);
    }
    ro.setup = "folds=sixty";
    rc = load_str(&d, "Time,Extension,Load\n0.1,0,0\n", &ro);
    EXPECT_TRUE(rc == MFT_ERR_ARG && has_sub(d.msg, "setup option") && has_sub(d.msg, "1..64"));
    ro.setup = "specimen=3";
    rc = load_str(&d, "Time,Extension,Load\n0.1,0,0\n", &ro);
    EXPECT_TRUE(rc == MFT_ERR_ARG && has_sub(d.msg, "KEY one of"));
    {   /* several files: the option holds for each, so they agree */
        const char *paths[2];
        paths[0] = tpath(1, "lab_a.txt");
        paths[1] = tpath(2, "lab_b.txt");
        EXPECT_TRUE(write_text(paths[0], "R: 2 mm\nTime,Extension,Load\n0.1,0,0\n", 35) == 0);
        EXPECT_TRUE(write_text(paths[1], "R: 2 mm\nFolds: 2\nTime,Extension,Load\n0.1,0,1\n", 45) == 0);
        ro.setup = "folds=3";
        rc = mft_cal_load_files(&d, 2, paths, &ro, NULL);
        EXPECT_EQ_INT(rc, MFT_OK);
        if (rc == MFT_OK) {
            EXPECT_TRUE(d.folds == 3 && d.nspec == 2 && d.n == 2);
            EXPECT_NEAR(d.col[MFT_CAL_COL_F][1], 1.0, 0.0);
            mft_cal_data_free(&d);
        }
    }
}

int main(void)
{
    const char *base = getenv("TMPDIR");
    unsigned long tag = (unsigned long)time(NULL) ^ ((unsigned long)clock() << 8) ^ (unsigned long)(size_t)&base;
    snprintf(tmpdir, sizeof tmpdir, "%s", base && base[0] ? base : "/tmp");
    {
        /* a private directory: create it through a file name unique to this run */
        char cmd[400];
        snprintf(cmd, sizeof cmd, "%s/mft_cal_data_%lx", tmpdir, tag);
        snprintf(tmpdir, sizeof tmpdir, "%.255s", cmd);
        snprintf(cmd, sizeof cmd, "mkdir -p '%s'", tmpdir);
        if (system(cmd) != 0) { printf("cannot create %s\n0 passed, 1 failed\n", tmpdir); return 1; }
    }
    test_formats();
    test_files();
    test_machine_split();
    test_generator_exports();
    test_rejections();
    test_command_key();
    test_numbers();
    test_many_trials();
    test_locale();
    test_round_trip();
    test_fuzz();
    test_lab_exports();
    {
        char cmd[400];
        snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
        if (system(cmd) != 0) printf("  could not remove %s\n", tmpdir);
    }
    return mft_test_report();
}
