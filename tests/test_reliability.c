/* test_reliability.c - bad input gets an error code and a message naming the
 * field, every loop has a bound, results are finite before MFT_OK, and every
 * option struct resolves its defaults in one place (docs/RELIABILITY.md).
 * Each check below is a regression test of a defect of the reliability list
 * (most crashed, hung or returned MFT_OK on the old code). */
#include "mft.h"
#include "tests/mft_test.h"
#include <stdio.h>

static int has(const char *msg, const char *word) { return msg && strstr(msg, word) != NULL; }

/* the table of docs/RELIABILITY.md: each bad input and what it now gets */
static void show(const char *input, int code, const char *msg)
{
    const char *r = mft_result_string(code), *e = strchr(r, ':');
    printf("  bad input | %-44s | %.*s | %s\n", input, e ? (int)(e - r) : (int)strlen(r), r, msg ? msg : "");
}

static void small_model(mft_model *M, int N)
{
    mft_config c = mft_config_default();
    char msg[256];
    c.n_modules = N;
    if (mft_model_init(M, &c, msg, sizeof msg) != MFT_OK) printf("  model init failed: %s\n", msg);
}

/* ---- NULL, negative and absurd sizes ---------------------------------- */
static void test_null_and_sizes(void)
{
    mft_model M;
    mft_solve_info inf;
    mft_stability_info si;
    mft_history h;
    double x[64], r[64], A[4] = {1, 0, 0, 1}, b[2] = {1, 1}, roots[64];
    int piv[2], bits[8] = {1, 0, 1, 1, 0, 0, 1, 0};
    char lab[32] = "unchanged";
    TEST_SECTION("NULL arguments and negative sizes");
    small_model(&M, 2);
    memset(x, 0, sizeof x);
    EXPECT_EQ_INT(mft_reference(NULL, MFT_CONTROL_FORCE, x, &inf), MFT_ERR_ARG);
    EXPECT_TRUE(has(inf.msg, "model"));
    show("mft_reference(NULL, ...)", MFT_ERR_ARG, inf.msg);
    EXPECT_EQ_INT(mft_reference(&M, MFT_CONTROL_FORCE, NULL, &inf), MFT_ERR_ARG);
    EXPECT_EQ_INT(mft_reference(&M, 7, x, &inf), MFT_ERR_ARG);
    EXPECT_EQ_INT(mft_stability(NULL, NULL, x, &si, NULL, NULL), MFT_ERR_ARG);
    EXPECT_EQ_INT(mft_stability(&M, NULL, NULL, &si, NULL, NULL), MFT_ERR_ARG);
    EXPECT_EQ_INT(mft_history_init(&h, NULL, MFT_CONTROL_FORCE, 4, x, sizeof x), MFT_ERR_ARG);
    EXPECT_TRUE(has(h.msg, "model"));
    show("mft_history_init(h, NULL, ...)", MFT_ERR_ARG, h.msg);
    show("mft_stability(NULL, ...), mft_residual(NULL..)", mft_stability(NULL, NULL, x, &si, NULL, NULL), "(code only)");
    show("mft_model_nx(NULL, ...), mft_fold_states(NULL..)", mft_model_nx(NULL, 0), "(negative code returned)");
    EXPECT_EQ_INT(mft_history_init(NULL, &M, MFT_CONTROL_FORCE, 4, x, sizeof x), MFT_ERR_ARG);
    EXPECT_TRUE(mft_history_size(NULL, MFT_CONTROL_FORCE, 4) == 0);
    EXPECT_TRUE(mft_history_size(&M, MFT_CONTROL_FORCE, -3) == 0);
    EXPECT_TRUE(mft_dyn_history_size(NULL, MFT_CONTROL_FORCE, 4) == 0);
    EXPECT_EQ_INT(mft_history_alloc(&h, &M, MFT_CONTROL_FORCE, 0), MFT_ERR_ARG);
    EXPECT_TRUE(has(h.msg, "cap"));
    EXPECT_TRUE(mft_model_nx(NULL, MFT_CONTROL_FORCE) < 0);
    EXPECT_TRUE(mft_model_nx(&M, 5) < 0);
    EXPECT_EQ_INT(mft_model_nx(&M, MFT_CONTROL_FORCE), 4 * 2 - 1 + 2 * 2 + 3 * 2 - 1);
    EXPECT_TRUE(mft_fold_states(NULL, x, bits) < 0);
    EXPECT_TRUE(mft_fold_states(&M, NULL, bits) < 0);
    EXPECT_EQ_INT(mft_residual(NULL, NULL, x, r, NULL), MFT_ERR_ARG);
    EXPECT_EQ_INT(mft_residual(&M, NULL, NULL, r, NULL), MFT_ERR_ARG);
    EXPECT_EQ_INT(mft_residual(&M, NULL, x, NULL, NULL), MFT_ERR_ARG);
    EXPECT_EQ_INT(mft_newton(NULL, NULL, x, NULL, &inf, NULL), MFT_ERR_ARG);
    /* negative sizes: no read or write out of bounds, no MFT_OK */
    EXPECT_EQ_INT(mft_lu_solve(-1, A, b, piv), MFT_ERR_ARG);
    show("mft_lu_solve(n = -1, ...)", mft_lu_solve(-1, A, b, piv), "(code only)");
    EXPECT_EQ_INT(mft_lu_solve(2, NULL, b, piv), MFT_ERR_ARG);
    EXPECT_EQ_INT(mft_lu_solve(100000, A, b, piv), MFT_ERR_ARG); /* n*n overflows an int */
    EXPECT_EQ_INT(mft_cholesky_solve(-4, A, b), MFT_ERR_ARG);
    EXPECT_EQ_INT(mft_lu_solve(2, A, b, piv), MFT_OK);
    EXPECT_EQ_INT(mft_state_label(bits, -1, lab), MFT_ERR_ARG);
    show("mft_state_label(bits, nbits = -1, buf)", mft_state_label(bits, -1, lab), "(code only; buf untouched)");
    EXPECT_TRUE(strcmp(lab, "unchanged") == 0);
    EXPECT_EQ_INT(mft_state_label(bits, 65, lab), MFT_ERR_ARG);
    EXPECT_EQ_INT(mft_state_label(NULL, 3, lab), MFT_ERR_ARG);
    EXPECT_EQ_INT(mft_state_label(bits, 7, lab), MFT_OK);
    EXPECT_TRUE(strcmp(lab, "59") == 0); /* 1011001 -> 0x59 */
    memset(roots, 0, sizeof roots);
    EXPECT_EQ_INT(mft_newton_deflated(&M, NULL, x, roots, 1, -5, NULL, &inf, NULL), MFT_ERR_ARG);
    EXPECT_TRUE(has(inf.msg, "ld"));
    show("mft_newton_deflated(..., ld = -5, ...)", MFT_ERR_ARG, inf.msg);
    EXPECT_EQ_INT(mft_newton_deflated(&M, NULL, x, roots, -1, 0, NULL, &inf, NULL), MFT_ERR_ARG);
    EXPECT_EQ_INT(mft_newton_deflated(&M, NULL, x, NULL, 2, M.nq, NULL, &inf, NULL), MFT_ERR_ARG);
    /* studies */
    EXPECT_TRUE(mft_fold_bit_helical(&M, 5) < 0);
    EXPECT_TRUE(mft_fold_bit_circular(&M, -1) < 0);
    EXPECT_TRUE(mft_fold_bit_helical(NULL, 0) < 0);
    EXPECT_EQ_INT(mft_sweep_seed(&M, 1ULL << 40, x), MFT_ERR_ARG);
    {
        /* counts and indices come back through out-parameters, never as a code */
        int idx = 7, ne = 7, len = 7;
        EXPECT_EQ_INT(mft_state_find(NULL, 3, "0", &idx), MFT_ERR_ARG);
        EXPECT_EQ_INT(idx, -1);
        EXPECT_EQ_INT(mft_state_find(NULL, 0, "0", &idx), MFT_ERR_NOT_FOUND); /* "not found" is its own code */
        EXPECT_EQ_INT(idx, -1);
        EXPECT_EQ_INT(mft_state_find(NULL, 0, "0", NULL), MFT_ERR_ARG);
        EXPECT_EQ_INT(mft_graph_hamming(NULL, 3, NULL, 0, &ne), MFT_ERR_ARG);
        EXPECT_EQ_INT(ne, 0);
        EXPECT_EQ_INT(mft_graph_hamming(NULL, 0, NULL, 0, NULL), MFT_ERR_ARG);
        {
            int edges[2] = {0, 9}, path[4];
            EXPECT_EQ_INT(mft_graph_shortest_path(3, edges, 1, 0, 0, 1, path, 4, &len, NULL), MFT_ERR_ARG); /* edge to 9 */
            EXPECT_EQ_INT(mft_graph_shortest_path(3, NULL, 2, 0, 0, 1, path, 4, &len, NULL), MFT_ERR_ARG);
            EXPECT_EQ_INT(len, 0);
            edges[1] = 2;
            EXPECT_EQ_INT(mft_graph_shortest_path(3, edges, 1, 0, 0, 1, path, 4, &len, NULL), MFT_OK); /* unreachable */
            EXPECT_EQ_INT(len, 0);
            EXPECT_EQ_INT(mft_graph_shortest_path(3, edges, 1, 0, 2, 0, path, 4, &len, NULL), MFT_OK);
            EXPECT_TRUE(len == 2 && path[0] == 2 && path[1] == 0);
            EXPECT_EQ_INT(mft_graph_shortest_path(3, edges, 1, 0, 2, 0, path, 1, &len, NULL), MFT_ERR_CAPACITY);
        }
    }
    {
        /* the histogram converts only checked values to int */
        double v[4] = {0.5, 0.0 * HUGE_VAL, 1e300, -1e300};
        int cnt[2] = {7, 7};
        EXPECT_EQ_INT(mft_histogram(v, 4, 0.0, 1.0, 2, cnt), MFT_OK);
        EXPECT_EQ_INT(cnt[0] + cnt[1], 1);
        EXPECT_EQ_INT(mft_histogram(v, 4, 1.0, 0.0, 2, cnt), MFT_ERR_ARG); /* empty range */
    }
    /* law evaluators on a NULL law: NaN, not a crash */
    EXPECT_TRUE(mft_law_force(NULL, 0.1) != mft_law_force(NULL, 0.1));
    EXPECT_TRUE(mft_law_segment(NULL, 0.1) < 0);
    {
        double T = 0.0;
        EXPECT_EQ_INT(mft_kinetic_energy(NULL, x, x, 0.0, &T, NULL), MFT_ERR_ARG); /* told apart from out of memory */
        EXPECT_TRUE(T != T);                                                /* NaN unless MFT_OK */
        EXPECT_EQ_INT(mft_kinetic_energy(&M, x, x, -1.0, &T, NULL), MFT_ERR_ARG);
        EXPECT_EQ_INT(mft_kinetic_energy(&M, x, x, 0.0, NULL, NULL), MFT_ERR_ARG);
    }
    {
        /* the kinematics evaluators report bad input instead of only writing NaN */
        double w[2], X[2 * 7 * MFT_MAX_MODULES], S[9];
        mft_end e;
        mft_energies en;
        EXPECT_EQ_INT(mft_module_elongations(&M, x, M.N, w), MFT_ERR_ARG);
        EXPECT_TRUE(w[0] != w[0]);
        EXPECT_EQ_INT(mft_module_constraints(NULL, x, 0, w), MFT_ERR_ARG);
        EXPECT_EQ_INT(mft_global_nodes(&M, NULL, X), MFT_ERR_ARG);
        EXPECT_EQ_INT(mft_end_outputs(&M, NULL, &e), MFT_ERR_ARG);
        EXPECT_EQ_INT(mft_energies_eval(NULL, NULL, x, &en), MFT_ERR_ARG);
        EXPECT_EQ_INT(mft_element_moments(&M, 3, S), MFT_ERR_ARG);
        EXPECT_EQ_INT(mft_strip_phase_fractions(NULL, 0.0, 0.1, S), MFT_ERR_ARG);
        EXPECT_EQ_INT(mft_sym_eig(0, NULL, NULL, NULL), MFT_ERR_ARG);
    }
}

/* ---- option fields: zero = default, out of range = error naming it ----- */
static void test_option_errors(void)
{
    mft_model M;
    mft_history h;
    mft_dyn_history dh;
    mft_qs_opts q;
    mft_dyn_opts d;
    mft_newton_opts n;
    mft_solve_info inf;
    mft_config c;
    char msg[256];
    double x[64];
    int st;
    TEST_SECTION("out-of-range option fields are errors with the field named");
    small_model(&M, 2);
    EXPECT_EQ_INT(mft_history_alloc(&h, &M, MFT_CONTROL_FORCE, 8), MFT_OK);
    EXPECT_EQ_INT(mft_dyn_history_alloc(&dh, &M, MFT_CONTROL_FORCE, 8), MFT_OK);

    q = mft_qs_opts_default();
    q.nsteps = -3;
    EXPECT_EQ_INT(mft_quasistatic(&M, &q, &h, NULL), MFT_ERR_ARG);
    EXPECT_TRUE(has(h.msg, "nsteps"));
    show("qs opts.nsteps = -3", MFT_ERR_ARG, h.msg);
    q = mft_qs_opts_default();
    q.newton.solver = 42;
    st = mft_quasistatic(&M, &q, &h, NULL);
    EXPECT_EQ_INT(st, MFT_ERR_ARG);
    EXPECT_TRUE(has(h.msg, "solver") && !has(h.msg, "LAPACKE"));
    show("qs opts.newton.solver = 42", st, h.msg);
    q = mft_qs_opts_default();
    q.load_end.control = MFT_CONTROL_DISP; /* history was sized for force control */
    q.load_end.uz = -1.0;
    st = mft_quasistatic(&M, &q, &h, NULL);
    EXPECT_EQ_INT(st, MFT_ERR_CONTROL);
    EXPECT_TRUE(has(h.msg, "control"));
    show("qs control DISP into a force-control history", st, h.msg);
    q = mft_qs_opts_default();
    q.load_end.Fz = 0.0 * HUGE_VAL;
    EXPECT_EQ_INT(mft_quasistatic(&M, &q, &h, NULL), MFT_ERR_NONFINITE);
    EXPECT_TRUE(has(h.msg, "load_end"));
    q = mft_qs_opts_default();
    q.stability = 3;
    EXPECT_EQ_INT(mft_quasistatic(&M, &q, &h, NULL), MFT_ERR_ARG);
    EXPECT_TRUE(has(h.msg, "stability"));

    /* Newton: max_iter above the bound is refused (it overflowed an int in the
     * fallback, max_iter * 4); the bound itself is accepted */
    memset(x, 0, sizeof x);
    n = mft_newton_opts_default();
    n.max_iter = 600000000;
    EXPECT_EQ_INT(mft_newton(&M, NULL, x, &n, &inf, NULL), MFT_ERR_ARG);
    EXPECT_TRUE(has(inf.msg, "max_iter"));
    show("newton max_iter = 6e8 (int overflow of 4*max_iter)", MFT_ERR_ARG, inf.msg);
    n.max_iter = -1;
    EXPECT_EQ_INT(mft_newton(&M, NULL, x, &n, &inf, NULL), MFT_ERR_ARG);
    n = mft_newton_opts_default();
    n.tol_res = -1e-9;
    EXPECT_EQ_INT(mft_newton(&M, NULL, x, &n, &inf, NULL), MFT_ERR_ARG);
    EXPECT_TRUE(has(inf.msg, "tol_res"));
    n = mft_newton_opts_default();
    n.lm = 0.0 * HUGE_VAL;
    EXPECT_EQ_INT(mft_newton(&M, NULL, x, &n, &inf, NULL), MFT_ERR_ARG);
    n = mft_newton_opts_default();
    n.max_iter = MFT_NEWTON_MAX_ITER;
    EXPECT_EQ_INT(mft_reference(&M, MFT_CONTROL_FORCE, x, &inf), MFT_OK);
    EXPECT_EQ_INT(mft_newton(&M, NULL, x, &n, &inf, NULL), MFT_OK);

    /* dynamics: NaN / inf times return (no hang), with the field named */
    d = mft_dyn_opts_default();
    d.h_max = 0.0 * HUGE_VAL;
    EXPECT_EQ_INT(mft_dynamic(&M, &d, &dh, NULL), MFT_ERR_NONFINITE);
    EXPECT_TRUE(has(dh.msg, "h_max"));
    show("mft_dynamic h_max = NaN (never returned)", MFT_ERR_NONFINITE, dh.msg);
    d = mft_dyn_opts_default();
    d.t_end = 0.0 * HUGE_VAL;
    EXPECT_EQ_INT(mft_dynamic(&M, &d, &dh, NULL), MFT_ERR_NONFINITE);
    EXPECT_TRUE(has(dh.msg, "t_end") && dh.count == 0);
    show("mft_dynamic t_end = NaN (MFT_OK, no steps)", MFT_ERR_NONFINITE, dh.msg);
    d.t_end = HUGE_VAL;
    EXPECT_EQ_INT(mft_dynamic(&M, &d, &dh, NULL), MFT_ERR_NONFINITE);
    d = mft_dyn_opts_default();
    d.rho_inf = -0.5; /* was silently taken as 0 */
    EXPECT_EQ_INT(mft_dynamic(&M, &d, &dh, NULL), MFT_ERR_ARG);
    EXPECT_TRUE(has(dh.msg, "rho_inf"));
    show("mft_dynamic rho_inf = -0.5 (was taken as 0)", MFT_ERR_ARG, dh.msg);
    d = mft_dyn_opts_default();
    d.mu = -1.0;
    EXPECT_EQ_INT(mft_dynamic(&M, &d, &dh, NULL), MFT_ERR_ARG);
    EXPECT_TRUE(has(dh.msg, "mu"));
    d = mft_dyn_opts_default();
    d.c_helic[1] = -2.0;
    EXPECT_EQ_INT(mft_dynamic(&M, &d, &dh, NULL), MFT_ERR_ARG);
    EXPECT_TRUE(has(dh.msg, "c_helic[1]"));
    d = mft_dyn_opts_default();
    d.n_t_out = 3; /* without t_out */
    EXPECT_EQ_INT(mft_dynamic(&M, &d, &dh, NULL), MFT_ERR_ARG);
    d = mft_dyn_opts_default();
    d.t_end = 1e12; d.h_max = 1e-9; /* below the round-off of t */
    EXPECT_EQ_INT(mft_dynamic(&M, &d, &dh, NULL), MFT_ERR_ARG);
    EXPECT_TRUE(has(dh.msg, "h_max"));
    /* a cap on the steps: 7 attempts, then MFT_ERR_LIMIT with the records so far */
    d = mft_dyn_opts_default();
    d.t_end = 0.01; d.n_out = 4; d.h_max = 0.0005; d.max_steps = 7; d.load_end.Fz = 0.2;
    st = mft_dynamic(&M, &d, &dh, NULL);
    EXPECT_EQ_INT(st, MFT_ERR_LIMIT);
    EXPECT_TRUE(has(dh.msg, "max_steps") && dh.count >= 1 && dh.failed_t >= 0.0);
    show("mft_dynamic max_steps = 7 (a run of ~20 steps)", st, dh.msg);
    d.max_steps = 0; /* default: the same run completes */
    EXPECT_EQ_INT(mft_dynamic(&M, &d, &dh, NULL), MFT_OK);
    EXPECT_EQ_INT(dh.count, 5);

    /* configuration: a negative H, absurd sizes, distinct codes from a
     * control mismatch and a file that cannot be written */
    c = mft_config_default();
    c.H = -1.0;
    EXPECT_EQ_INT(mft_model_init(&M, &c, msg, sizeof msg), MFT_ERR_GEOMETRY);
    EXPECT_TRUE(has(msg, "config.H"));
    show("config.H = -1", MFT_ERR_GEOMETRY, msg);
    c = mft_config_default();
    c.R = 1e308; /* H = pi R overflowed to inf */
    EXPECT_EQ_INT(mft_model_init(&M, &c, msg, sizeof msg), MFT_ERR_GEOMETRY);
    EXPECT_TRUE(has(msg, "R"));
    show("config.R = 1e308 (H = inf)", MFT_ERR_GEOMETRY, msg);
    c = mft_config_default();
    c.n_modules = -2;
    EXPECT_EQ_INT(mft_model_init(&M, &c, msg, sizeof msg), MFT_ERR_ARG);
    EXPECT_TRUE(has(msg, "n_modules"));
    show("config.n_modules = -2", MFT_ERR_ARG, msg);
    small_model(&M, 2);
    EXPECT_EQ_INT(mft_history_write_csv("/nonexistent-dir/rel/h.csv", &M, &h), MFT_ERR_IO);
    show("mft_history_write_csv to a missing directory", MFT_ERR_IO, "(code only)");
    EXPECT_TRUE(MFT_ERR_IO != MFT_ERR_CONTROL && MFT_ERR_CONTROL != MFT_ERR_GEOMETRY);
    EXPECT_TRUE(strstr(mft_result_string(MFT_ERR_LIMIT), "MFT_ERR_LIMIT") != NULL);
    mft_history_free(&h);
    mft_dyn_history_free(&dh);
}

/* ---- defaults: one function per struct, zeroed == default -------------- */
static int newton_eq(const mft_newton_opts *a, const mft_newton_opts *b)
{
    return a->solver == b->solver && a->max_iter == b->max_iter && a->tol_res == b->tol_res &&
           a->tol_step == b->tol_step && a->relax == b->relax && a->no_fallback == b->no_fallback && a->lm == b->lm;
}
static int cont_eq(const mft_cont_opts *a, const mft_cont_opts *b)
{
    return a->max_steps == b->max_steps && a->ds == b->ds && a->ds_min == b->ds_min && a->ds_max == b->ds_max &&
           a->lambda_min == b->lambda_min && a->lambda_max == b->lambda_max && a->direction == b->direction &&
           a->lambda_weight == b->lambda_weight && a->max_iter == b->max_iter && a->tol_res == b->tol_res &&
           a->tol_locate == b->tol_locate && a->no_locate == b->no_locate && a->no_stability == b->no_stability &&
           a->stop_closed == b->stop_closed && a->no_contact == b->no_contact && a->stop == b->stop &&
           a->stop_user == b->stop_user && a->corner_after == b->corner_after;
}
static int sweep_eq(const mft_sweep_opts *a, const mft_sweep_opts *b)
{
    return a->tol_merge == b->tol_merge && a->no_perturb == b->no_perturb && a->perturb == b->perturb &&
           a->max_angle == b->max_angle && newton_eq(&a->newton, &b->newton);
}

static void test_defaults(void)
{
    mft_newton_opts n0, n1, nz;
    mft_qs_opts q0, q1, qz;
    mft_dyn_opts d0, d1, dz;
    mft_sweep_opts s0, s1, sz;
    mft_ramp_opts r0, r1, rz;
    mft_model M, Mz;
    mft_config cz;
    mft_history h;
    mft_dyn_history dh;
    char msg[MFT_MSG_LEN];
    TEST_SECTION("defaults: *_default() and a zeroed struct resolve to the same values");
    memset(&nz, 0, sizeof nz);
    EXPECT_EQ_INT(mft_newton_opts_resolve(&nz, &n0, msg), MFT_OK);
    n1 = mft_newton_opts_default();
    EXPECT_TRUE(newton_eq(&n0, &n1));
    EXPECT_EQ_INT(mft_newton_opts_resolve(NULL, &n1, msg), MFT_OK);
    EXPECT_TRUE(newton_eq(&n0, &n1));
    EXPECT_EQ_INT(n0.max_iter, 60);
    EXPECT_NEAR(n0.tol_res, 1e-9, 0.0);
    EXPECT_NEAR(n0.tol_step, 1e-9, 0.0);
    EXPECT_NEAR(n0.lm, 1e-12, 0.0);

    memset(&qz, 0, sizeof qz);
    EXPECT_EQ_INT(mft_qs_opts_resolve(&qz, &q0, msg), MFT_OK);
    q1 = mft_qs_opts_default();
    EXPECT_EQ_INT(mft_qs_opts_resolve(&q1, &q1, msg), MFT_OK);
    EXPECT_TRUE(q0.nsteps == q1.nsteps && q0.stability == q1.stability && newton_eq(&q0.newton, &q1.newton));
    EXPECT_EQ_INT(q0.nsteps, 40);
    EXPECT_EQ_INT(q0.newton.max_iter, 60);

    memset(&dz, 0, sizeof dz);
    EXPECT_EQ_INT(mft_dyn_opts_resolve(&dz, &d0, msg), MFT_OK);
    d1 = mft_dyn_opts_default();
    EXPECT_NEAR(d1.h_max, 0.0, 0.0); /* derived: stays 0 in the default */
    EXPECT_EQ_INT(mft_dyn_opts_resolve(&d1, &d1, msg), MFT_OK);
    EXPECT_TRUE(d0.t_end == d1.t_end && d0.n_out == d1.n_out && d0.h_max == d1.h_max &&
                d0.max_halvings == d1.max_halvings && d0.grow_after == d1.grow_after && d0.dq_max == d1.dq_max &&
                d0.rho_inf == d1.rho_inf && d0.mu == d1.mu && d0.max_steps == d1.max_steps &&
                newton_eq(&d0.newton, &d1.newton));
    EXPECT_NEAR(d0.t_end, 1.0, 0.0);
    EXPECT_EQ_INT(d0.n_out, 100);
    EXPECT_NEAR(d0.h_max, 0.01, 1e-15);
    EXPECT_EQ_INT(d0.max_halvings, 24);
    EXPECT_EQ_INT(d0.grow_after, 3);
    EXPECT_NEAR(d0.dq_max, 0.2, 0.0);
    EXPECT_NEAR(d0.mu, MFT_DYN_MU_DEFAULT, 0.0);
    EXPECT_EQ_INT(d0.max_steps, 1000000);
    EXPECT_EQ_INT(d0.newton.max_iter, 20); /* the integrator's own documented default */

    memset(&sz, 0, sizeof sz);
    EXPECT_EQ_INT(mft_sweep_opts_resolve(&sz, &s0, msg), MFT_OK);
    s1 = mft_sweep_opts_default();
    EXPECT_EQ_INT(mft_sweep_opts_resolve(&s1, &s1, msg), MFT_OK);
    EXPECT_TRUE(sweep_eq(&s0, &s1));
    EXPECT_EQ_INT(s0.newton.max_iter, 400); /* the sweep's own relaxation default */
    EXPECT_NEAR(s0.newton.tol_res, 1e-7, 0.0);
    EXPECT_EQ_INT(s0.newton.relax, 1);
    EXPECT_NEAR(s0.max_angle, 0.5 * TC_PI, 1e-15);

    memset(&rz, 0, sizeof rz);
    EXPECT_EQ_INT(mft_ramp_opts_resolve(&rz, &r0, msg), MFT_OK);
    r1 = mft_ramp_opts_default();
    EXPECT_EQ_INT(mft_ramp_opts_resolve(&r1, &r1, msg), MFT_OK);
    EXPECT_TRUE(r0.fmax == r1.fmax && r0.umax == r1.umax && r0.nsteps == r1.nsteps && r0.nbisect == r1.nbisect &&
                r0.ramps == r1.ramps && sweep_eq(&r0.sweep, &r1.sweep) && sweep_eq(&r0.sweep, &s0));
    EXPECT_TRUE(r0.fmax == 3.0 && r0.umax == 8.0 && r0.nsteps == 60 && r0.nbisect == 6 && r0.ramps == 15);

    /* continuation: default, zeroed and NULL resolve to the same values */
    {
        mft_cont_opts c0, c1, c2, cz0;
        memset(&cz0, 0, sizeof cz0);
        EXPECT_EQ_INT(mft_cont_opts_resolve(&cz0, &c0, msg), MFT_OK);
        c1 = mft_cont_opts_default();
        EXPECT_EQ_INT(mft_cont_opts_resolve(&c1, &c1, msg), MFT_OK);
        EXPECT_EQ_INT(mft_cont_opts_resolve(NULL, &c2, msg), MFT_OK);
        EXPECT_TRUE(cont_eq(&c0, &c1) && cont_eq(&c0, &c2));
        EXPECT_TRUE(c0.max_steps == 400 && c0.ds == 0.02 && c0.ds_min == 1e-6 && c0.direction == 1 &&
                    c0.lambda_weight == 1.0 && c0.max_iter == 12 && c0.tol_res == 1e-10 && c0.tol_locate == 1e-11);
        EXPECT_NEAR(c0.ds_max, 20.0 * 0.02, 1e-15); /* derived from ds */
        cz0.ds = 0.1;
        EXPECT_EQ_INT(mft_cont_opts_resolve(&cz0, &c0, msg), MFT_OK);
        EXPECT_NEAR(c0.ds_max, 2.0, 1e-15);
        cz0.tol_locate = -1.0;
        EXPECT_EQ_INT(mft_cont_opts_resolve(&cz0, &c0, msg), MFT_ERR_ARG);
        EXPECT_TRUE(has(msg, "tol_locate"));
        cz0.tol_locate = 0.0;
        cz0.direction = 2;
        EXPECT_EQ_INT(mft_cont_opts_resolve(&cz0, &c0, msg), MFT_ERR_ARG);
        EXPECT_TRUE(has(msg, "direction"));
        cz0.direction = 0;
        cz0.lambda_max = 0.0 * HUGE_VAL;
        EXPECT_EQ_INT(mft_cont_opts_resolve(&cz0, &c0, msg), MFT_ERR_NONFINITE);
        EXPECT_TRUE(has(msg, "lambda_max"));
    }

    /* the configuration resolves in mft_model_init: zeroed == default */
    memset(&cz, 0, sizeof cz);
    EXPECT_EQ_INT(mft_model_init(&Mz, &cz, msg, sizeof msg), MFT_OK);
    EXPECT_EQ_INT(mft_model_init(&M, NULL, msg, sizeof msg), MFT_OK);
    EXPECT_TRUE(M.N == Mz.N && M.N == 6 && M.R == Mz.R && M.H == Mz.H && M.eps == Mz.eps && M.kin == Mz.kin);

    /* errors from resolve name the field */
    rz.ramps = 99;
    EXPECT_EQ_INT(mft_ramp_opts_resolve(&rz, &r0, msg), MFT_ERR_ARG);
    EXPECT_TRUE(has(msg, "ramps"));
    memset(&sz, 0, sizeof sz);
    sz.newton.max_iter = -5;
    EXPECT_EQ_INT(mft_sweep_opts_resolve(&sz, &s0, msg), MFT_ERR_ARG);
    EXPECT_TRUE(has(msg, "newton.max_iter"));

    /* one rule for NULL options: NULL = defaults, in the drivers too */
    small_model(&M, 2);
    EXPECT_EQ_INT(mft_history_alloc(&h, &M, MFT_CONTROL_FORCE, 41), MFT_OK);
    EXPECT_EQ_INT(mft_quasistatic(&M, NULL, &h, NULL), MFT_OK);
    EXPECT_EQ_INT(h.count, 41);
    mft_history_free(&h);
    EXPECT_EQ_INT(mft_dyn_history_alloc(&dh, &M, MFT_CONTROL_FORCE, 101), MFT_OK);
    EXPECT_EQ_INT(mft_dynamic(&M, NULL, &dh, NULL), MFT_OK);
    EXPECT_EQ_INT(dh.count, 101);
    mft_dyn_history_free(&dh);
}

/* ---- one history mechanism behind both drivers --------------------------- */
static int first_line(const char *path, char *buf, size_t n)
{
    FILE *f = fopen(path, "r");
    int ok = f && fgets(buf, (int)n, f) != NULL;
    if (f) fclose(f);
    return ok;
}

static void test_history_core(void)
{
    mft_model M;
    mft_history h;
    mft_dyn_history dh;
    static char buf[1 << 16];
    char qs_head[4096], dyn_head[4096];
    const char *qs_csv = "out_test_reliability_qs.csv", *dyn_csv = "out_test_reliability_dyn.csv";
    size_t a, b;
    TEST_SECTION("history: one core sizes, checks, carves and writes both history types");
    small_model(&M, 3);
    a = mft_history_size(&M, MFT_CONTROL_FORCE, 5);
    b = mft_dyn_history_size(&M, MFT_CONTROL_FORCE, 5);
    /* per record: the record struct, x (nx) and nodes (N*7*2); the dynamic one adds v (nq) */
    EXPECT_EQ_INT(a, 5 * (sizeof(mft_record) + sizeof(double) * (size_t)(mft_model_nx(&M, 0) + 3 * 7 * 2)) + 16);
    EXPECT_EQ_INT(b - a, 5 * (sizeof(mft_dyn_record) - sizeof(mft_record) + sizeof(double) * (size_t)M.nq));
    EXPECT_EQ_INT(mft_history_size(NULL, MFT_CONTROL_FORCE, 5), 0);
    EXPECT_EQ_INT(mft_dyn_history_size(&M, 7, 5), 0);
    /* the same checks and messages, named after each type */
    EXPECT_EQ_INT(mft_history_init(&h, NULL, MFT_CONTROL_FORCE, 5, buf, sizeof buf), MFT_ERR_ARG);
    EXPECT_TRUE(has(h.msg, "mft_history_init: model is NULL"));
    EXPECT_EQ_INT(mft_dyn_history_init(&dh, NULL, MFT_CONTROL_FORCE, 5, buf, sizeof buf), MFT_ERR_ARG);
    EXPECT_TRUE(has(dh.msg, "mft_dyn_history_init: model is NULL"));
    EXPECT_EQ_INT(mft_dyn_history_init(&dh, &M, MFT_CONTROL_FORCE, 5, buf, b - 1), MFT_ERR_NOMEM);
    EXPECT_TRUE(has(dh.msg, "mft_dyn_history_size"));
    EXPECT_EQ_INT(mft_history_alloc(&h, &M, MFT_CONTROL_FORCE, 0), MFT_ERR_ARG);
    EXPECT_TRUE(has(h.msg, "cap = 0"));
    /* carved records: every array inside the buffer, disjoint and in order */
    EXPECT_EQ_INT(mft_dyn_history_init(&dh, &M, MFT_CONTROL_FORCE, 5, buf, b), MFT_OK);
    EXPECT_TRUE((char *)dh.rec[0].x >= buf + 5 * sizeof(mft_dyn_record) && dh.rec[0].v == dh.rec[0].x + dh.nx &&
                dh.rec[0].nodes == dh.rec[0].v + M.nq && dh.rec[1].x == dh.rec[0].nodes + 3 * 7 * 2 &&
                (char *)(dh.rec[4].nodes + 3 * 7 * 2) <= buf + b);
    EXPECT_TRUE(dh.cap == 5 && dh.nq == M.nq && dh.failed_t == -1.0 && dh.owned == NULL);
    /* both CSV writers name the coordinates the same way */
    EXPECT_EQ_INT(mft_history_alloc(&h, &M, MFT_CONTROL_FORCE, 3), MFT_OK);
    EXPECT_EQ_INT(mft_history_write_csv(qs_csv, &M, &h), MFT_OK);
    EXPECT_EQ_INT(mft_dyn_history_write_csv(dyn_csv, &M, &dh), MFT_OK);
    EXPECT_TRUE(first_line(qs_csv, qs_head, sizeof qs_head) && first_line(dyn_csv, dyn_head, sizeof dyn_head));
    {
        const char *q = strstr(qs_head, ",u0,"), *d = strstr(dyn_head, ",u0,"), *v = strstr(dyn_head, ",v_u0,");
        /* the coordinate block of the dynamic header is the quasi-static one */
        EXPECT_TRUE(q && d && v && strlen(q) == (size_t)(v - d) + 1 && strncmp(q, d, (size_t)(v - d)) == 0);
        EXPECT_TRUE(strstr(dyn_head, ",gamma1,v_u0,") != NULL && strstr(qs_head, ",phi2_2,gamma0,gamma1\n") != NULL);
        EXPECT_TRUE(strstr(dyn_head, ",v_phi2_2,v_gamma0,v_gamma1\n") != NULL);
    }
    remove(qs_csv);
    remove(dyn_csv);
    EXPECT_EQ_INT(mft_history_write_csv(qs_csv, NULL, &h), MFT_ERR_ARG);
    mft_history_free(&h);
}

/* ---- a caller workspace gives the same results as an allocating call ---- */
static void test_workspaces(void)
{
    mft_model M;
    mft_history h1, h2;
    mft_qs_opts qo = mft_qs_opts_default();
    static mft_state s1[16], s2[16];
    int n1 = 0, n2 = 0, i, same = 1;
    size_t wq, ws;
    void *w;
    TEST_SECTION("workspaces: the *_workspace_size buffer gives the results of work = NULL, bit for bit");
    small_model(&M, 2);
    wq = mft_quasistatic_workspace_size(&M, MFT_CONTROL_FORCE);
    ws = mft_sweep_workspace_size(&M);
    EXPECT_TRUE(wq > 0 && ws > 0);
    EXPECT_EQ_INT(mft_quasistatic_workspace_size(NULL, MFT_CONTROL_FORCE), 0);
    EXPECT_EQ_INT(mft_sweep_workspace_size(NULL), 0);
    EXPECT_EQ_INT(mft_newton_deflated_workspace_size(0), 0);
    EXPECT_EQ_INT(mft_inertia_workspace_size(NULL), 0);
    qo.nsteps = 6; qo.load_end.Fz = 1.0;
    EXPECT_EQ_INT(mft_history_alloc(&h1, &M, MFT_CONTROL_FORCE, 7), MFT_OK);
    EXPECT_EQ_INT(mft_history_alloc(&h2, &M, MFT_CONTROL_FORCE, 7), MFT_OK);
    w = malloc(wq > ws ? wq : ws);
    EXPECT_EQ_INT(mft_quasistatic(&M, &qo, &h1, NULL), MFT_OK);
    EXPECT_EQ_INT(mft_quasistatic(&M, &qo, &h2, w), MFT_OK);
    EXPECT_EQ_INT(h1.count, h2.count);
    for (i = 0; i < h1.count && i < h2.count; ++i)
        if (memcmp(h1.rec[i].x, h2.rec[i].x, sizeof(double) * (size_t)h1.nx) != 0) same = 0;
    EXPECT_TRUE(same);
    EXPECT_EQ_INT(mft_sweep(&M, NULL, s1, 16, &n1, NULL, NULL, NULL), MFT_OK);
    EXPECT_EQ_INT(mft_sweep(&M, NULL, s2, 16, &n2, NULL, NULL, w), MFT_OK);
    EXPECT_TRUE(n1 == n2 && n1 == 2); /* two modules, Table S1: closed and the open connector */
    for (i = 0; i < n1 && i < n2; ++i)
        if (strcmp(s1[i].label, s2[i].label) != 0 || memcmp(s1[i].x, s2[i].x, sizeof(double) * (size_t)s1[i].nx) != 0)
            same = 0;
    EXPECT_TRUE(same);
    free(w);
    mft_history_free(&h1);
    mft_history_free(&h2);
}

/* ---- results are finite before MFT_OK ----------------------------------- */
static void test_finite_results(void)
{
    mft_model M;
    mft_history h;
    mft_qs_opts q = mft_qs_opts_default();
    int i, k, ok = 1;
    TEST_SECTION("every record of a successful run is finite");
    small_model(&M, 3);
    EXPECT_EQ_INT(mft_history_alloc(&h, &M, MFT_CONTROL_FORCE, 11), MFT_OK);
    q.nsteps = 10;
    q.load_end.Fz = 1.0;
    EXPECT_EQ_INT(mft_quasistatic(&M, &q, &h, NULL), MFT_OK);
    EXPECT_TRUE(h.msg[0] == 0);
    for (i = 0; i < h.count; ++i) {
        for (k = 0; k < h.nx; ++k) ok &= h.rec[i].x[k] == h.rec[i].x[k] && h.rec[i].x[k] - h.rec[i].x[k] == 0.0;
        ok &= h.rec[i].e.total - h.rec[i].e.total == 0.0;
    }
    EXPECT_TRUE(ok);
    /* a load the structure cannot carry: an error with the step named, records kept */
    q.load_end.Fz = 1e9;
    q.nsteps = 2;
    EXPECT_TRUE(mft_quasistatic(&M, &q, &h, NULL) < 0);
    EXPECT_TRUE(h.count >= 1 && has(h.msg, "step"));
    mft_history_free(&h);
}

int main(void)
{
    test_null_and_sizes();
    test_option_errors();
    test_defaults();
    test_history_core();
    test_workspaces();
    test_finite_results();
    return mft_test_report();
}
