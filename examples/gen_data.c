/* gen_data.c - simulated Circular Folded Tube experiments for the
 * calibration loop of mft.h (the generator itself is examples/gen_data.h).
 *
 *   cc -std=c99 -O2 -I. examples/gen_data.c -o gen_data -lm
 *   ./gen_data --seed 7 --out data.csv --truth truth.txt        # one draw of the family
 *   ./gen_data --seed 7 --control displacement --effect compliance --out d.csv
 *   ./gen_data --seed 7 --export out/spec --sep tab --decimal-comma
 *   ./gen_data --legacy --effect friction --out data.csv        # the fixed protocol
 *
 * Default: every choice of the protocol is drawn from --seed over the
 * whole family (docs/GENERATOR.md): control mode, folds, radius, law,
 * specimens, trials per specimen, trial kinds and stops, ramps, holds,
 * reversals, sampling rate, scatter in each law parameter, AR(1) noise and
 * one hidden effect (--effect fixes it, --control fixes the mode). The data
 * file does not declare the effect; the truth goes to a separate file.
 *
 * --export PREFIX writes one machine-style file per specimen
 * (PREFIX_1.txt, ...): a text preamble, quoted "Time","Extension","Load"
 * headers with a units row, --sep comma|semicolon|tab, --decimal-comma,
 * --compression-positive, --per-trial (one file per trial).
 *
 * --legacy: the fixed protocol of gen_make (gen_config options below);
 * any option only it has (--structure mft, --noise, --dF, --Fmin, --Fmax,
 * --scatter, --gravity, --samples, --declare-noise, --modules, --l, --beta,
 * --R, --amp, --tau, --effect periodic) selects it too.
 *
 * Define GEN_DATA_NO_MAIN to include this file as a library (older tests
 * do; new code includes gen_data.h).
 */
#ifndef GEN_DATA_NO_MAIN
#define MFT_IMPLEMENTATION
#endif
#include "mft.h"
#include "gen_data.h"

#ifndef GEN_DATA_NO_MAIN
static int gen_write(const char *path, const char *s)
{
    FILE *fp = path ? fopen(path, "wb") : stdout;
    if (!fp) { fprintf(stderr, "gen_data: cannot write %s\n", path); return 1; }
    fputs(s, fp);
    if (path) fclose(fp);
    return 0;
}

static int gen_usage_legacy(FILE *f, int rc)
{
    fprintf(f,
            "usage: gen_data --legacy [--effect none|damping|friction|gravity|rest_offset|compliance|creep|sensor_offset|stiffening|periodic]\n"
            "                [--amp X] [--tau S] [--seed N] [--specimens J] [--trials T] [--folds N]\n"
            "                [--noise SD] [--scatter S] [--gravity 0..3] [--dF N] [--Fmin N] [--Fmax N]\n"
            "                [--declare-noise] [--out FILE] [--truth FILE]\n"
            "                [--structure cft|mft] [--modules N] [--R mm] [--l mm] [--beta deg] [--samples K]\n"
            "  mft: effects none, compliance, sensor_offset, periodic; defaults 3 modules, Fmax 1.6, Fmin -0.15 N\n");
    return rc;
}
static int gen_main_legacy(int argc, char **argv)
{
    gen_config c = gen_default();
    const char *out = NULL, *truth = "truth.txt";
    char *csv = NULL, *tr = NULL;
    int i, rc, fmin_set = 0, fmax_set = 0;
    for (i = 1; i < argc; ++i) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--legacy")) continue;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) return gen_usage_legacy(stdout, 0);
        if (!strcmp(a, "--declare-noise")) { c.declare_noise = 1; continue; }
        if (!v) { fprintf(stderr, "gen_data: %s needs a value\n", a); return 2; }
        if (!strcmp(a, "--effect")) c.effect = v;
        else if (!strcmp(a, "--amp")) c.amp = atof(v);
        else if (!strcmp(a, "--tau")) c.tau = atof(v);
        else if (!strcmp(a, "--seed")) c.seed = strtoull(v, NULL, 10);
        else if (!strcmp(a, "--specimens")) c.specimens = atoi(v);
        else if (!strcmp(a, "--trials")) c.trials = atoi(v);
        else if (!strcmp(a, "--folds")) c.folds = atoi(v);
        else if (!strcmp(a, "--noise")) c.noise_sd = atof(v);
        else if (!strcmp(a, "--scatter")) c.scatter = atof(v);
        else if (!strcmp(a, "--gravity")) c.gravity = atoi(v);
        else if (!strcmp(a, "--dF")) c.dF = atof(v);
        else if (!strcmp(a, "--Fmin")) { c.Fmin = atof(v); fmin_set = 1; }
        else if (!strcmp(a, "--Fmax")) { c.Fmax = atof(v); fmax_set = 1; }
        else if (!strcmp(a, "--out")) out = v;
        else if (!strcmp(a, "--truth")) truth = v;
        else if (!strcmp(a, "--modules")) c.modules = atoi(v);
        else if (!strcmp(a, "--l")) c.l = atof(v);
        else if (!strcmp(a, "--beta")) c.beta_deg = atof(v);
        else if (!strcmp(a, "--R")) c.R = atof(v);
        else if (!strcmp(a, "--samples")) c.samples_per_step = atoi(v);
        else if (!strcmp(a, "--structure")) {
            if (!strcmp(v, "cft")) c.structure = 0;
            else if (!strcmp(v, "mft")) c.structure = 1;
            else { fprintf(stderr, "gen_data: --structure cft or mft\n"); return 2; }
        } else {
            return gen_usage_legacy(stderr, 2);
        }
        ++i;
    }
    if (c.specimens < 1 || c.trials < 1 || c.folds < 1 || c.folds > MFT_CAL_MAX_FOLDS) {
        fprintf(stderr, "gen_data: need specimens, trials >= 1 and folds in 1..%d\n", MFT_CAL_MAX_FOLDS);
        return 2;
    }
    if (c.structure == 1) {
        if (!fmax_set) c.Fmax = 1.6;
        if (!fmin_set) c.Fmin = -0.15;
        rc = gen_make_mft(&c, &csv, &tr);
        if (rc) { fprintf(stderr, "gen_data: effect '%s' not generated for an MFT (none, compliance, sensor_offset, periodic) or the MFT solve failed (%d)\n", c.effect, rc); return 2; }
    } else {
        rc = gen_make(&c, &csv, &tr);
        if (rc) { fprintf(stderr, "gen_data: unknown effect '%s'\n", c.effect); return 2; }
    }
    rc = gen_write(out, csv) | gen_write(truth, tr);
    free(csv);
    free(tr);
    return rc;
}

static int gen_usage(FILE *f, int rc)
{
    fprintf(f,
            "usage: gen_data [--seed N] [--effect NAME|random] [--control force|displacement|random]\n"
            "                [--preset family|s10] [--specimens J] [--trials T] [--folds N] [--amp-scale X]\n"
            "                [--out FILE] [--truth FILE]\n"
            "                [--export PREFIX [--sep comma|semicolon|tab] [--decimal-comma]\n"
            "                 [--compression-positive] [--per-trial]]\n"
            "  effects: damping friction gravity rest_offset compliance creep sensor_offset\n"
            "           none drift temperature stiffening (the last three are outside the library)\n"
            "       gen_data --legacy ...   the fixed protocol (gen_data --legacy --help)\n");
    return rc;
}

static int gen_main_family(int argc, char **argv)
{
    gen_family fam = gen_family_default();
    gen_protocol p;
    gen_dataset d;
    gen_export_opts eo;
    const char *out = NULL, *truth = NULL, *export_prefix = NULL;
    unsigned long long seed = 1;
    int i, rc = 0, per_trial = 0;
    memset(&eo, 0, sizeof eo);
    eo.sep = ';';
    for (i = 1; i < argc; ++i) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) return gen_usage(stdout, 0);
        if (!strcmp(a, "--decimal-comma")) { eo.decimal_comma = 1; continue; }
        if (!strcmp(a, "--compression-positive")) { eo.compression_positive = 1; continue; }
        if (!strcmp(a, "--per-trial")) { per_trial = 1; continue; }
        if (!v) { fprintf(stderr, "gen_data: %s needs a value\n", a); return 2; }
        if (!strcmp(a, "--seed")) seed = strtoull(v, NULL, 10);
        else if (!strcmp(a, "--effect")) {
            fam.effect = !strcmp(v, "random") ? -1 : gen_fx_index(v);
            if (fam.effect < 0 && strcmp(v, "random")) { fprintf(stderr, "gen_data: unknown effect '%s'\n", v); return 2; }
        } else if (!strcmp(a, "--control")) {
            if (!strcmp(v, "force")) fam.control = GEN_CTRL_FORCE;
            else if (!strcmp(v, "displacement")) fam.control = GEN_CTRL_DISP;
            else if (!strcmp(v, "random")) fam.control = -1;
            else { fprintf(stderr, "gen_data: --control force|displacement|random\n"); return 2; }
        } else if (!strcmp(a, "--specimens")) fam.spec_min = fam.spec_max = atoi(v);
        else if (!strcmp(a, "--trials")) fam.tps_min = fam.tps_max = atoi(v);
        else if (!strcmp(a, "--folds")) fam.folds_min = fam.folds_max = atoi(v);
        else if (!strcmp(a, "--amp-scale")) fam.amp_scale = atof(v);
        else if (!strcmp(a, "--preset")) {
            int ctl = fam.control, eff = fam.effect;
            if (!strcmp(v, "s10")) fam = gen_family_s10();
            else if (!strcmp(v, "family")) fam = gen_family_default();
            else { fprintf(stderr, "gen_data: --preset family|s10\n"); return 2; }
            if (eff >= 0) fam.effect = eff;
            if (ctl >= 0 && !strcmp(v, "family")) fam.control = ctl;
        }
        else if (!strcmp(a, "--out")) out = v;
        else if (!strcmp(a, "--truth")) truth = v;
        else if (!strcmp(a, "--export")) export_prefix = v;
        else if (!strcmp(a, "--sep")) {
            eo.sep = !strcmp(v, "tab") ? '\t' : !strcmp(v, "semicolon") ? ';' : !strcmp(v, "comma") ? ',' : 0;
            if (!eo.sep) { fprintf(stderr, "gen_data: --sep comma|semicolon|tab\n"); return 2; }
        } else {
            return gen_usage(stderr, 2);
        }
        ++i;
    }
    if (fam.spec_min < 1 || fam.spec_min > GEN_MAX_SPEC || fam.tps_min < 1 || fam.tps_min > GEN_MAX_TPS ||
        fam.folds_min < 1 || fam.folds_min > GEN_MAX_FOLDS) {
        fprintf(stderr, "gen_data: specimens 1..%d, trials 1..%d, folds 1..%d\n", GEN_MAX_SPEC, GEN_MAX_TPS, GEN_MAX_FOLDS);
        return 2;
    }
    if (eo.decimal_comma && eo.sep == ',') { fprintf(stderr, "gen_data: --decimal-comma needs --sep semicolon or tab\n"); return 2; }
    if (gen_draw(&p, seed, &fam)) { fprintf(stderr, "gen_data: no valid draw for seed %llu\n", seed); return 1; }
    if (gen_run(&p, &fam, &d)) { fprintf(stderr, "gen_data: simulation failed for seed %llu\n", seed); return 1; }
    if (out || !export_prefix) {
        gen_str s = {NULL, 0, 0};
        gen_write_csv(&p, &d, &s);
        rc |= gen_write(out, s.s);
        free(s.s);
    }
    if (export_prefix) {
        int sp, k;
        for (sp = 0; sp < p.nspec && !rc; ++sp)
            for (k = per_trial ? 1 : 0; k <= (per_trial ? p.tps : 0) && !rc; ++k) {
                gen_str s = {NULL, 0, 0};
                char path[1024];
                if (per_trial) snprintf(path, sizeof path, "%s_%d_%d.txt", export_prefix, sp + 1, k);
                else snprintf(path, sizeof path, "%s_%d.txt", export_prefix, sp + 1);
                eo.trial = k;
                if (gen_write_export(&p, &d, sp, &eo, &s)) rc = 1;
                else rc |= gen_write(path, s.s);
                free(s.s);
            }
    }
    {
        gen_str s = {NULL, 0, 0};
        gen_write_truth(&p, &d, &s);
        rc |= gen_write(truth ? truth : "truth.txt", s.s);
        free(s.s);
    }
    gen_dataset_free(&d);
    return rc;
}

/* options only the fixed protocol has: they select it (as --legacy does) */
static int gen_legacy_only(const char *a, const char *v)
{
    static const char *const only[] = {"--legacy", "--structure", "--noise", "--scatter", "--gravity", "--dF", "--Fmin",
                                       "--Fmax", "--samples", "--declare-noise", "--modules", "--l", "--beta", "--R",
                                       "--amp", "--tau", NULL};
    int k;
    for (k = 0; only[k]; ++k) if (!strcmp(a, only[k])) return 1;
    return !strcmp(a, "--effect") && v && !strcmp(v, "periodic");
}

int main(int argc, char **argv)
{
    int i;
    for (i = 1; i < argc; ++i)
        if (gen_legacy_only(argv[i], i + 1 < argc ? argv[i + 1] : NULL)) return gen_main_legacy(argc, argv);
    return gen_main_family(argc, argv);
}
#endif
