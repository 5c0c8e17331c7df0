/* test_gen_data.c - the test-data generator of examples/gen_data.h checked
 * against closed forms, so that the ground truth the calibration tests
 * score against is itself tested:
 *   - the draws cover the family (both control modes, every trial kind and
 *     stop, stepwise and continuous ramps, holds, reversals, open starts
 *     under negative force, one trial per specimen, every effect), and the
 *     same seed gives the same file;
 *   - force control, trials starting closed, up to the first instability:
 *     u = sum_i max(w_start_i, w0 + (F - drift t + g_i - Ff) / (Lc k1 s))
 *         + C (F - drift t) + d0 + alpha dT   (each effect on its own);
 *     the first fold snaps between the two samples that bracket its
 *     instability force Lc k1 l1 - g_i + Ff;
 *   - displacement control, one fold, no friction: the force is the law at
 *     the crosshead position, F = Lc s f(X - d0 - alpha dT - C F - w0) - g +
 *     drift t, on every sample: the negative-stiffness segment included;
 *   - the AR(1) noise has the drawn SD and lag-1 coefficient;
 *   - the library's forward model, given the drawn law and effect, follows
 *     every generated trial to a fraction of the noise (rate-independent
 *     effects, both control modes; at most 2 % of samples, at a snap that
 *     falls one sample apart, beyond 0.25 x): the two simulations are independent
 *     and agree on what each effect means;
 *   - the machine export has its preamble, quoted headers, units row,
 *     separator, decimal commas and sign, and the library's reader reads
 *     it back to the written precision.
 */
#include "mft.h"
#include "tests/mft_test.h"
#include "examples/gen_data.h"


static gen_family small_family(int control, int effect)
{
    gen_family f = gen_family_default();
    f.control = control;
    f.effect = effect;
    f.spec_max = 3;
    f.tps_max = 3;
    f.max_samples = 20000;
    return f;
}

/* f(x) of the truth law (own copy: the check must not reuse gen_fl) */
static double law_f(const double *q, double x)
{
    if (x < q[3]) return q[0] * x;
    if (x < q[4]) return q[0] * q[3] + q[1] * (x - q[3]);
    return q[0] * q[3] + q[1] * (q[4] - q[3]) + q[2] * (x - q[4]);
}

static double temp_at(const gen_protocol *p, double ts)
{
    return p->temp_amp * sin(2.0 * 3.14159265358979323846 * ts / p->temp_period + p->temp_phase);
}

static void test_coverage(void)
{
    gen_family f = gen_family_default();
    int s, seen_ctrl[2] = {0, 0}, seen_kind[3] = {0, 0, 0}, seen_stop[3] = {0, 0, 0}, seen_fx[GEN_FX_COUNT];
    int stepwise = 0, cont = 0, holds = 0, revs = 0, open_neg = 0, one_tps = 0, one_spec = 0, ten_spec = 0, t;
    double fs_lo = 1e9, fs_hi = 0, phi_hi = 0;
    memset(seen_fx, 0, sizeof seen_fx);
    for (s = 1; s <= 300; ++s) {
        gen_protocol p;
        if (gen_draw(&p, (unsigned long long)s, &f)) { EXPECT_MSG(0, "draw %d failed", s); continue; }
        seen_ctrl[p.control]++;
        seen_fx[p.effect]++;
        one_tps += p.tps == 1;
        one_spec += p.nspec == 1;
        ten_spec += p.nspec == 10;
        if (p.fs < fs_lo) fs_lo = p.fs;
        if (p.fs > fs_hi) fs_hi = p.fs;
        if (p.noise_phi > phi_hi) phi_hi = p.noise_phi;
        for (t = 0; t < p.ntrial; ++t) {
            const gen_trial_plan *pl = &p.plan[t];
            seen_kind[pl->kind]++;
            seen_stop[pl->stop]++;
            stepwise += pl->stepwise;
            cont += !pl->stepwise;
            holds += pl->nholds > 0;
            revs += pl->nrevs > 0;
            open_neg += pl->start_open && pl->start_F < 0.0;
        }
    }
    EXPECT_MSG(seen_ctrl[0] > 100 && seen_ctrl[1] > 100, "both control modes drawn (%d force, %d displacement)", seen_ctrl[0], seen_ctrl[1]);
    for (t = 0; t < GEN_FX_COUNT; ++t) EXPECT_MSG(seen_fx[t] >= 10, "effect %s drawn (%d of 300)", gen_fx_names[t], seen_fx[t]);
    for (t = 0; t < 3; ++t) EXPECT_MSG(seen_kind[t] > 50, "trial kind %s drawn (%d)", gen_kind_names[t], seen_kind[t]);
    for (t = 0; t < 3; ++t) EXPECT_MSG(seen_stop[t] > 50, "stop %s drawn (%d)", gen_stop_names[t], seen_stop[t]);
    EXPECT_MSG(stepwise > 50 && cont > 50 && holds > 50 && revs > 50 && open_neg > 50,
          "stepwise %d, continuous %d, holds %d, reversals %d, open starts under F < 0 %d", stepwise, cont, holds, revs, open_neg);
    EXPECT_MSG(one_tps > 20 && one_spec > 10 && ten_spec > 10, "one trial per specimen in %d files, one specimen in %d, ten in %d",
          one_tps, one_spec, ten_spec);
    EXPECT_MSG(fs_lo < 1.5 && fs_hi > 15.0 && phi_hi > 0.7, "sampling %.2f..%.1f Hz, AR(1) up to %.2f", fs_lo, fs_hi, phi_hi);
    {
        /* the S10 protocol as the SI states it */
        gen_family g = gen_family_s10();
        gen_protocol q;
        int good = 0, nd = 0;
        for (s = 1; s <= 20; ++s) {
            int ok = !gen_draw(&q, (unsigned long long)s, &g) && q.nspec == 10 && q.control == GEN_CTRL_FORCE && q.nrates == 2;
            for (t = 0; ok && t < q.ntrial; ++t)
                ok = q.plan[t].stop == GEN_STOP_AT && !q.plan[t].stepwise && q.plan[t].kind != GEN_KIND_CYC &&
                     (q.plan[t].kind == GEN_KIND_EXT) == !q.plan[t].start_open && (t % 4 != 1 || q.plan[t].kind == GEN_KIND_CON);
            good += ok;
            ++nd;
        }
        EXPECT_MSG(good == nd, "S10 preset: ten specimens, extension from closed and contraction from open, every trial ending at "
                          "its instability, continuous ramps at two rates (%d of %d draws)", good, nd);
    }
    {
        gen_protocol a, b;
        gen_dataset da, db;
        gen_family g = small_family(-1, -1);
        gen_str sa = {NULL, 0, 0}, sb = {NULL, 0, 0};
        /* seed 219: damping under displacement control, 3 specimens of one
         * trial (the damped substeps inside the solve for the force), 89
         * samples; seed 77, the same case with 542, took 6x the CPU */
        int ok = !gen_draw(&a, 219, &g) && !gen_draw(&b, 219, &g) && !gen_run(&a, &g, &da) && !gen_run(&b, &g, &db);
        EXPECT_MSG(ok && a.effect == GEN_FX_DAMPING && a.control == GEN_CTRL_DISP && a.nspec == 3,
                   "seed 219 draws and runs twice (damping, displacement control, 3 specimens: %s)", ok ? "yes" : "no");
        if (ok) {
            gen_write_csv(&a, &da, &sa);
            gen_write_csv(&b, &db, &sb);
            EXPECT_MSG(sa.len == sb.len && memcmp(sa.s, sb.s, sa.len) == 0, "same seed, same file (%d bytes)", (int)sa.len);
            free(sa.s); free(sb.s);
            gen_dataset_free(&da); gen_dataset_free(&db);
        }
    }
}

/* force control: the closed branch up to the first instability, each
 * rate-independent effect on its own */
static void test_force_closed_branch(void)
{
    static const int fx[] = {GEN_FX_NONE, GEN_FX_FRICTION, GEN_FX_GRAVITY, GEN_FX_REST_OFFSET, GEN_FX_COMPLIANCE,
                             GEN_FX_SENSOR_OFFSET, GEN_FX_DRIFT, GEN_FX_TEMPERATURE};
    int k, s;
    for (k = 0; k < (int)(sizeof fx / sizeof fx[0]); ++k) {
        double worst = 0.0, scale = 1.0;
        int checked = 0, snaps = 0, snap_ok = 0;
        for (s = 0; s < 6; ++s) {
            gen_family f = small_family(GEN_CTRL_FORCE, fx[k]);
            gen_protocol p;
            gen_dataset d;
            int tr, i, j;
            if (gen_draw(&p, 500u + 31u * (unsigned)k + (unsigned)s, &f) || gen_run(&p, &f, &d)) { EXPECT_MSG(0, "draw/run %s %d", gen_fx_names[fx[k]], s); continue; }
            scale = p.folds * p.law_nom[3];
            for (tr = 0; tr < p.ntrial; ++tr) {
                const gen_trial_plan *pl = &p.plan[tr];
                const double *q = p.spec_law[pl->specimen];
                double Lc = 2.0 * 3.14159265358979323846 * p.R, gs = p.gravity == MFT_CAL_GRAVITY_FREE_END_DOWN ? 1.0 : p.gravity == MFT_CAL_GRAVITY_FREE_END_UP ? -1.0 : 0.0;
                double T0 = p.temp_amp != 0 ? temp_at(&p, pl->t_session) : 0.0, Fmax = -1e300;
                int end = d.trial_start[tr + 1], ev = d.event[tr];
                if (pl->start_open) continue;
                for (i = d.trial_start[tr]; i < end; ++i) {
                    double t = d.t[i], Ft = d.F[i] - p.drift_rate * t, dT = p.temp_amp != 0 ? temp_at(&p, pl->t_session + t) - T0 : 0.0;
                    double sfac = 1.0 - p.temp_beta * (dT + T0), u = p.C * Ft + p.d0 + p.temp_alpha * dT;
                    if (ev >= 0 && i - d.trial_start[tr] >= ev) {
                        /* the first snap: between the last sample below the
                         * smallest instability load and this one */
                        double Fc = 1e300;
                        for (j = 0; j < p.folds; ++j) {
                            double fc = Lc * sfac * q[0] * q[3] * (1.0 + p.imperf[pl->specimen][j]) - gs * p.W * (p.folds - j) + p.Ff;
                            if (fc < Fc) Fc = fc;
                        }
                        ++snaps;
                        if (Fmax <= Fc * (1.0 + 1e-3) && Ft >= Fc * (1.0 - 1e-3)) ++snap_ok;
                        else printf("  snap at F %g (largest before %g), instability %g\n", Ft, Fmax, Fc);
                        break;
                    }
                    if (p.Ff > 0 && i + 1 < end && d.F[i + 1] < d.F[i]) break; /* friction: the first loading leg only (a reversal may
                                                                               peak between two samples) */
                    for (j = 0; j < p.folds; ++j) {
                        double P = Ft + gs * p.W * (p.folds - j), w_start = p.w0 + gs * p.W * (p.folds - j) / (Lc * q[0] * (1.0 - p.temp_beta * T0));
                        double w = p.w0 + (P - p.Ff) / (Lc * q[0] * sfac);
                        if (w_start < 0) w_start = 0;
                        if (p.Ff > 0 && w < w_start) w = w_start;
                        u += w < 0.0 ? 0.0 : w;
                    }
                    if (fabs(d.clean[i] - u) > worst) worst = fabs(d.clean[i] - u);
                    ++checked;
                    if (Ft > Fmax) Fmax = Ft;
                }
            }
            gen_dataset_free(&d);
        }
        EXPECT_MSG(checked > 100 && worst < 1e-8 * scale, "force control, %s: closed branch to %.2g of n l1 on %d samples",
              gen_fx_names[fx[k]], worst / scale, checked);
        EXPECT_MSG(snaps > 0 && snap_ok == snaps, "force control, %s: %d of %d first snaps at the instability force", gen_fx_names[fx[k]],
              snap_ok, snaps);
    }
}

/* displacement control, one fold: F is the law at the crosshead */
static void test_disp_one_fold(void)
{
    static const int fx[] = {GEN_FX_NONE, GEN_FX_GRAVITY, GEN_FX_REST_OFFSET, GEN_FX_SENSOR_OFFSET, GEN_FX_COMPLIANCE, GEN_FX_DRIFT,
                             GEN_FX_TEMPERATURE};
    int k, s;
    for (k = 0; k < (int)(sizeof fx / sizeof fx[0]); ++k) {
        double worst = 0.0, f1 = 1.0;
        int checked = 0, spin = 0;
        for (s = 0; s < 4; ++s) {
            gen_family f = small_family(GEN_CTRL_DISP, fx[k]);
            gen_protocol p;
            gen_dataset d;
            int tr, i;
            f.folds_min = f.folds_max = 1;
            if (gen_draw(&p, 900u + 17u * (unsigned)k + (unsigned)s, &f) || gen_run(&p, &f, &d)) { EXPECT_MSG(0, "draw/run disp %s %d", gen_fx_names[fx[k]], s); continue; }
            f1 = 2.0 * 3.14159265358979323846 * p.R * p.law_nom[0] * p.law_nom[3];
            for (tr = 0; tr < p.ntrial; ++tr) {
                const gen_trial_plan *pl = &p.plan[tr];
                const double *q = p.spec_law[pl->specimen];
                double Lc = 2.0 * 3.14159265358979323846 * p.R, gs = p.gravity == MFT_CAL_GRAVITY_FREE_END_DOWN ? 1.0 : p.gravity == MFT_CAL_GRAVITY_FREE_END_UP ? -1.0 : 0.0;
                double T0 = p.temp_amp != 0 ? temp_at(&p, pl->t_session) : 0.0, qq[5];
                int m;
                for (m = 0; m < 5; ++m) qq[m] = q[m];
                qq[3] *= 1.0 + p.imperf[pl->specimen][0];
                qq[4] *= 1.0 + p.imperf[pl->specimen][0];
                if (p.C * Lc * (-qq[1]) > 0.9) continue; /* compliance beyond the snap limit: hysteresis */
                for (i = d.trial_start[tr]; i < d.trial_start[tr + 1]; ++i) {
                    double t = d.t[i], dT = p.temp_amp != 0 ? temp_at(&p, pl->t_session + t) - T0 : 0.0, sfac = 1.0 - p.temp_beta * (dT + T0);
                    double Xt = d.u[i] - p.d0 - p.temp_alpha * dT, lo = -50.0, hi = 50.0, F = 0.0;
                    int it;
                    /* F = Lc s f(Xt - C F - w0) - g, solved by bisection (decreasing in F for C > 0) */
                    for (it = 0; it < 200; ++it) {
                        F = 0.5 * (lo + hi);
                        if (Lc * sfac * law_f(qq, Xt - p.C * F - p.w0) - gs * p.W - F > 0.0) lo = F; else hi = F;
                    }
                    F += p.drift_rate * t;
                    if (fabs(d.clean[i] - F) > worst) worst = fabs(d.clean[i] - F);
                    if (Xt - p.C * F - p.w0 > qq[3] * 1.05 && Xt - p.C * F - p.w0 < qq[4] * 0.95) ++spin;
                    ++checked;
                }
            }
            gen_dataset_free(&d);
        }
        EXPECT_MSG(checked > 100 && worst < 1e-8 * f1, "displacement control, one fold, %s: F = law(X) to %.2g of F1 on %d samples",
              gen_fx_names[fx[k]], worst / f1, checked);
        EXPECT_MSG(fx[k] == GEN_FX_COMPLIANCE || spin > 10, "displacement control, %s: %d samples held on the negative-stiffness segment",
              gen_fx_names[fx[k]], spin);
    }
}

static void test_noise(void)
{
    int ctrl;
    for (ctrl = 0; ctrl < 2; ++ctrl) {
        gen_family f = small_family(ctrl, GEN_FX_NONE);
        gen_protocol p;
        gen_dataset d;
        double s2 = 0.0, s01 = 0.0, s00 = 0.0;
        int i, n = 0, tr, seed;
        f.spec_min = f.spec_max = 4;
        f.tps_min = f.tps_max = 3;
        f.nfast_min = f.nfast_max = 60;
        for (seed = 40; seed < 400; ++seed) { /* a draw with a long record */
            double est = 0.0;
            if (gen_draw(&p, (unsigned long long)seed, &f)) continue;
            for (tr = 0; tr < p.ntrial; ++tr) est += p.plan[tr].wt[p.plan[tr].nwp - 1] * p.fs;
            if (est > 3000 && !gen_run(&p, &f, &d)) break;
        }
        if (seed == 400) { EXPECT_MSG(0, "no long record"); continue; }
        for (tr = 0; tr < p.ntrial; ++tr)
            for (i = d.trial_start[tr]; i < d.trial_start[tr + 1]; ++i) {
                double e = (ctrl ? d.F[i] : d.u[i]) - d.clean[i];
                s2 += e * e;
                ++n;
                if (i > d.trial_start[tr]) {
                    double e0 = (ctrl ? d.F[i - 1] : d.u[i - 1]) - d.clean[i - 1];
                    s01 += e * e0;
                    s00 += e0 * e0;
                }
            }
        {
            double sd = sqrt(s2 / n), rho = s01 / s00, se = sqrt((1.0 + p.noise_phi) / (1.0 - p.noise_phi) / n);
            EXPECT_MSG(fabs(sd / p.noise_sd - 1.0) < 6.0 * se + 0.02 && fabs(rho - p.noise_phi) < 0.06,
                  "%s control noise: SD %.4g (drawn %.4g), lag-1 %.3f (drawn %.3f), %d samples", ctrl ? "displacement" : "force", sd,
                  p.noise_sd, rho, p.noise_phi, n);
        }
        gen_dataset_free(&d);
    }
}

static void test_export(void)
{
    gen_family f = small_family(GEN_CTRL_FORCE, GEN_FX_NONE);
    gen_protocol p;
    gen_dataset d;
    gen_export_opts o;
    gen_str s = {NULL, 0, 0};
    int rows = 0, tr, bad = 0, sp = 0;
    const char *c;
    f.spec_min = f.spec_max = 2;
    f.tps_min = f.tps_max = 2;
    if (gen_draw(&p, 5, &f) || gen_run(&p, &f, &d)) { EXPECT_MSG(0, "export draw"); return; }
    memset(&o, 0, sizeof o);
    o.sep = '\t';
    o.decimal_comma = 1;
    o.compression_positive = 1;
    EXPECT_MSG(gen_write_export(&p, &d, sp, &o, &s) == 0, "export written");
    EXPECT_MSG(s.s && strstr(s.s, "\"Time\"\t\"Extension\"\t\"Load\"") && strstr(s.s, "\"(s)\"\t\"(mm)\"\t\"(N)\"") &&
              strstr(s.s, "Sample name: CFT-1") && strstr(s.s, "\"Cycle\""),
          "export: preamble, quoted headers with a units row, a Cycle column for two trials");
    {
        char want[32];
        snprintf(want, sizeof want, "R: %g mm", p.R);
        for (c = want; *c; ++c) if (*c == '.') want[c - want] = ',';
        EXPECT_MSG(s.s && strstr(s.s, want) != NULL, "export: header value with unit, decimal comma ('%s')", want);
    }
    /* data rows: tab separated, decimal commas, no decimal point */
    c = s.s ? strstr(s.s, "\"(N)\"\n") : NULL;
    if (c) {
        c += 6;
        while (*c) {
            const char *e = strchr(c, '\n');
            const char *x;
            if (!e) break;
            for (x = c; x < e; ++x) if (*x == '.') bad++;
            ++rows;
            c = e + 1;
        }
    }
    for (tr = 0; tr < p.ntrial; ++tr) if (p.plan[tr].specimen == sp) rows -= d.trial_start[tr + 1] - d.trial_start[tr];
    EXPECT_MSG(c && rows == 0 && bad == 0, "export: one row per sample of the specimen (diff %d), %d decimal points", rows, bad);
    {
        /* sign: the first row after the open-start rest with F > 0 is written negative */
        int i, found = 0;
        for (i = d.trial_start[0]; i < d.trial_start[1]; ++i)
            if (d.F[i] > 0.1) {
                char num[64], *q;
                snprintf(num, sizeof num, "%.6f", -d.F[i]);
                for (q = num; *q; ++q) if (*q == '.') *q = ',';
                found = strstr(s.s, num) != NULL;
                break;
            }
        EXPECT_MSG(found, "export: compression positive flips the sign of the load");
    }
    free(s.s);
    o.sep = ',';
    o.decimal_comma = 1;
    s.s = NULL; s.len = s.cap = 0;
    gen_write_export(&p, &d, 1, &o, &s);
    EXPECT_MSG(s.s && strstr(s.s, "\"Time\",\"Extension\",\"Load\"") && strstr(s.s, "Sample name: CFT-2"),
          "export with comma separator keeps decimal points");
    free(s.s);
    EXPECT_MSG(gen_write_export(&p, &d, 7, &o, &s) == -1, "export of a specimen that does not exist refused");
    gen_dataset_free(&d);
}

/* the machine export read back by the library's reader (one text per
 * specimen; the trial column "Cycle" named through the columns option) */
static void test_export_roundtrip(void)
{
    gen_family f = small_family(-1, -1);
    int seed, files = 0, ok = 0;
    double worst = 0.0;
    for (seed = 1; seed <= 8; ++seed) {
        gen_protocol p;
        gen_dataset d;
        gen_export_opts o;
        int sp;
        if (gen_draw(&p, (unsigned long long)seed, &f) || gen_run(&p, &f, &d)) { EXPECT_MSG(0, "round trip draw %d", seed); continue; }
        memset(&o, 0, sizeof o);
        o.sep = seed % 3 == 0 ? '\t' : seed % 3 == 1 ? ';' : ',';
        o.decimal_comma = o.sep != ',';
        o.compression_positive = seed % 2;
        for (sp = 0; sp < p.nspec; ++sp) {
            gen_str s = {NULL, 0, 0};
            mft_cal_read_opts ro;
            mft_cal_data cd;
            int tr, k = 0, rc, good;
            gen_write_export(&p, &d, sp, &o, &s);
            memset(&ro, 0, sizeof ro);
            ro.columns = p.tps > 1 ? "trial=Cycle" : NULL;
            ro.sign = o.compression_positive ? "compression-positive" : NULL;
            rc = mft_cal_parse_ex(&cd, s.s, s.len, &ro, NULL);
            free(s.s);
            ++files;
            if (rc != MFT_OK) { printf("  seed %d specimen %d: %s (line %d)\n", seed, sp + 1, cd.msg, cd.err_line); continue; }
            good = cd.ntrial == p.tps && cd.folds == p.folds && fabs(cd.R - p.R) < 1e-12 && cd.control == p.control &&
                   cd.gravity == p.gravity;
            for (tr = 0; tr < p.ntrial; ++tr) {
                int i;
                if (p.plan[tr].specimen != sp) continue;
                for (i = d.trial_start[tr]; i < d.trial_start[tr + 1]; ++i, ++k) {
                    double e = fabs(cd.col[MFT_CAL_COL_F][k] - d.F[i]) + fabs(cd.col[MFT_CAL_COL_U][k] - d.u[i]);
                    if (k >= cd.n) { good = 0; break; }
                    if (e > worst) worst = e;
                }
            }
            good = good && k == cd.n;
            ok += good;
            mft_cal_data_free(&cd);
        }
        gen_dataset_free(&d);
    }
    EXPECT_MSG(files > 8 && ok == files && worst < 2e-6,
          "machine export read back: %d of %d files (comma/semicolon/tab, decimal commas, sign), values to %.2g", ok, files, worst);
}

/* the library's CFT forward model (mft_cft_simulate) with the drawn
 * specimen law and effect, run along each clean trial from the trial's own
 * start state, reproduces the generator's noise-free channel: the two
 * independent simulations agree on every rate-independent effect, in both
 * control modes (friction: force control; the library's displacement model
 * has none) */
static void test_against_library_model(void)
{
    static const int fx[] = {GEN_FX_NONE, GEN_FX_GRAVITY, GEN_FX_REST_OFFSET, GEN_FX_COMPLIANCE, GEN_FX_SENSOR_OFFSET, GEN_FX_FRICTION};
    int ctrl, k, s;
    for (ctrl = 0; ctrl < 2; ++ctrl)
        for (k = 0; k < (int)(sizeof fx / sizeof fx[0]); ++k) {
            double worst = 0.0;
            int trials = 0, bad = 0, nsamp = 0, off = 0;
            if (ctrl == GEN_CTRL_DISP && fx[k] == GEN_FX_FRICTION) continue;
            for (s = 0; s < 3; ++s) {
                gen_family f = small_family(ctrl, fx[k]);
                gen_protocol p;
                gen_dataset d;
                int tr;
                if (gen_draw(&p, 300u + 13u * (unsigned)k + 101u * (unsigned)ctrl + (unsigned)s, &f) || gen_run(&p, &f, &d)) { EXPECT_MSG(0, "draw"); continue; }
                for (tr = 0; tr < p.ntrial; ++tr) {
                    const gen_trial_plan *pl = &p.plan[tr];
                    const double *q = p.spec_law[pl->specimen];
                    double kk[3], bb[2], *out;
                    int a = d.trial_start[tr], n = d.trial_start[tr + 1] - a, i, rc;
                    mft_cft_model m;
                    memset(&m, 0, sizeof m);
                    kk[0] = q[0]; kk[1] = q[1]; kk[2] = q[2]; bb[0] = q[3]; bb[1] = q[4];
                    mft_law_trilinear(&m.law, kk, bb);
                    m.folds = p.folds;
                    m.control = ctrl;
                    m.start_open = pl->start_open ? p.folds : 0;
                    m.R = p.R;
                    m.force_scale = 1.0;
                    m.gravity_sign = p.gravity == MFT_CAL_GRAVITY_FREE_END_DOWN ? 1.0 : p.gravity == MFT_CAL_GRAVITY_FREE_END_UP ? -1.0 : 0.0;
                    m.effect[MFT_CAL_P_FRICTION] = p.Ff;
                    m.effect[MFT_CAL_P_WEIGHT] = p.W;
                    m.effect[MFT_CAL_P_REST_OFFSET] = p.w0;
                    m.effect[MFT_CAL_P_COMPLIANCE] = p.C;
                    m.effect[MFT_CAL_P_SENSOR_OFFSET] = p.d0;
                    out = (double *)malloc(sizeof(double) * (size_t)n);
                    rc = out ? mft_cft_simulate(&m, n, d.t + a, ctrl ? d.u + a : d.F + a, out, NULL) : -1;
                    if (rc) ++bad;
                    for (i = 0; i < n && !rc; ++i) {
                        double r = fabs(out[i] - d.clean[a + i]) / p.noise_sd;
                        ++nsamp;
                        if (r > 0.25) ++off; /* a snap one sample apart: the generator's folds differ by 1e-4 */
                        else if (r > worst) worst = r;
                    }
                    free(out);
                    ++trials;
                }
                gen_dataset_free(&d);
            }
            EXPECT_MSG(bad == 0 && trials > 5 && off * 50 <= nsamp, "%s control, %s: the library's forward model reproduces %d generated trials: "
                  "%d of %d samples to %.3f x the noise, %d (a snap one sample apart) beyond 0.25 x",
                  ctrl ? "displacement" : "force", gen_fx_names[fx[k]], trials, nsamp - off, nsamp, worst, off);
        }
}

int main(void)
{
    test_coverage();
    test_force_closed_branch();
    test_disp_one_fold();
    test_noise();
    test_export();
    test_export_roundtrip();
    test_against_library_model();
    return mft_test_report();
}
