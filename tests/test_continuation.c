/* test_continuation.c - pseudo-arclength path following (section 14) and the
 * quasi-static driver's step control (section 13).
 *
 * Closed-form cases (docs/MODEL.md §15): bistable folds with the Table S1
 * trilinear law f (slopes 0.9, -0.2, 0.6 N/mm^2, breakpoints l1 = 0.2,
 * l2 = 1.3 mm), written as callback problems whose residual is the law
 * itself:
 *  - one fold under its force F: R = f(w) - F. The path is F = f(w); the
 *    limit points are the kinks of f: w = l1, F = f(l1) = 0.9 l1 = 0.18 and
 *    w = l2, F = f(l2) = 0.18 - 0.2 (l2 - l1) = -0.04; stable iff f'(w) > 0.
 *  - a two-fold chain in series under F (folds 1 and 2, law 2 = s * law 1,
 *    s = 1.5): both carry F, so the limit points are the kinks of each fold:
 *    F = 0.18 (fold 1 at l1), -0.04 (fold 1 at l2), then 0.27 and -0.06 for
 *    fold 2 (s times), each with the other fold's w = f^-1(F) on its
 *    current segment.
 *  - a symmetric chain of two equal folds under a prescribed total
 *    elongation u = w1 + w2 (multiplier F): on the symmetric branch
 *    w1 = w2 = u/2 the reduced Hessian on the constraint's null space
 *    (1, -1)/sqrt 2 is (f'(w1) + f'(w2))/2, which changes sign at u = 2 l1
 *    (F = 0.18) without a turn of u: a branch point.
 * The Table S1 MFT's first limit point is compared with the force ramp's
 * bracket of its snap, and the jump target (stable, lower in potential
 * energy at the limit load) with the ramp's state after it; the target's
 * branch, unloaded, turns at its own limit point, whose jump lands back on
 * the loading branch (the hysteresis loop); a 0.02 N ramp to 3 N relaxes
 * through both snaps;
 * under displacement control its symmetric path (all connectors alike) has a
 * branch point, and switching there must reach states off the traced path;
 * forward and back along uz returns to the start state. */
#include "mft.h"
#include "tests/mft_test.h"
#include "tests/test_common.h"

static mft_law law1, law2;

static int res_one(void *u, double F, const double *x, double *r, double *J)
{
    (void)u;
    r[0] = mft_law_force(&law1, x[0]) - F;
    if (J) J[0] = mft_law_stiffness(&law1, x[0]);
    return MFT_OK;
}

static int res_chain(void *u, double F, const double *x, double *r, double *J)
{
    (void)u;
    r[0] = mft_law_force(&law1, x[0]) - F;
    r[1] = mft_law_force(&law2, x[1]) - F;
    if (J) {
        J[0] = mft_law_stiffness(&law1, x[0]); J[1] = 0.0;
        J[2] = 0.0; J[3] = mft_law_stiffness(&law2, x[1]);
    }
    return MFT_OK;
}

/* x = (w1, w2, F), lambda = u: Lagrangian Psi(w1) + Psi(w2) - F (w1 + w2 - u) */
static int res_sym(void *u, double uz, const double *x, double *r, double *J)
{
    (void)u;
    r[0] = mft_law_force(&law1, x[0]) - x[2];
    r[1] = mft_law_force(&law1, x[1]) - x[2];
    r[2] = -(x[0] + x[1] - uz);
    if (J) {
        memset(J, 0, 9 * sizeof(double));
        J[0] = mft_law_stiffness(&law1, x[0]); J[2] = -1.0;
        J[4] = mft_law_stiffness(&law1, x[1]); J[5] = -1.0;
        J[6] = -1.0; J[7] = -1.0;
    }
    return MFT_OK;
}

/* dR/du of res_sym, given (the problem's dlambda): u enters the last row */
static int dl_sym(void *u, double uz, const double *x, const double *r, double *rl)
{
    (void)u; (void)uz; (void)x; (void)r;
    rl[0] = 0.0; rl[1] = 0.0; rl[2] = 1.0;
    return MFT_OK;
}

/* w on the segment `seg` of law L where f = F */
static double w_on_segment(const mft_law *L, int seg, double F)
{
    double w0 = seg == 0 ? 0.0 : L->brk[seg - 1], f0 = seg == 0 ? 0.0 : L->fb[seg - 1];
    return w0 + (F - f0) / L->k[seg];
}

static void test_one_fold(void)
{
    mft_cont_problem pb;
    mft_cont_opts o = mft_cont_opts_default();
    mft_path p, b;
    double x0 = 0.0, worst = 0.0, l1 = law1.brk[0], l2 = law1.brk[1];
    double F1 = 0.9 * l1, F2 = F1 - 0.2 * (l2 - l1);
    int i, nf = 0, stab_ok = 1, nreg = 0;
    TEST_SECTION("one bistable fold under force: path F = f(w), limit points at the kinks");
    memset(&pb, 0, sizeof pb);
    pb.nx = pb.nq = 1;
    pb.residual = res_one;
    pb.h_lambda = 1.0;
    o.ds = 0.05; o.lambda_min = -0.1; o.lambda_max = 0.5;
    mft_path_alloc(&p, 1, 400, NULL);
    EXPECT_EQ_INT(mft_continue_problem(&pb, 0.0, &x0, &o, &p), MFT_OK);
    EXPECT_EQ_INT(p.stop, MFT_STOP_BOUND);
    EXPECT_EQ_INT(p.nfold, 2);
    for (i = 0; i < p.count; ++i) {
        const mft_path_point *q = &p.pt[i];
        double w = q->x[0];
        worst = fmax(worst, fabs(q->lambda - mft_law_force(&law1, w)));
        if (q->kind == MFT_PT_REGULAR) {
            ++nreg;
            if (q->stable != (mft_law_stiffness(&law1, w) > 0.0) || q->nneg != (q->stable ? 0 : 1)) stab_ok = 0;
        }
        if (q->kind == MFT_PT_FOLD) {
            double wl = nf == 0 ? l1 : l2, Fl = nf == 0 ? F1 : F2;
            printf("   fold %d: w = %.12f (law %.3f), F = %.12f (law %.3f)\n", nf, w, wl, q->lambda, Fl);
            EXPECT_NEAR(w, wl, 1e-8);
            EXPECT_NEAR(q->lambda, Fl, 1e-8);
            ++nf;
        }
    }
    printf("   %d points, max |F - f(w)| = %.2e, %d factorizations\n", p.count, worst, p.nsolves);
    EXPECT_TRUE(worst < 1e-9);
    EXPECT_TRUE(nreg > 10);
    EXPECT_TRUE(stab_ok);
    /* the end point lies on the bound, on the open branch */
    EXPECT_NEAR(p.pt[p.count - 1].lambda, 0.5, 1e-12);
    EXPECT_NEAR(p.pt[p.count - 1].x[0], w_on_segment(&law1, 2, 0.5), 1e-9);
    /* back from the end: the same two folds, and the start branch again */
    mft_path_alloc(&b, 1, 400, NULL);
    o.direction = -1;
    EXPECT_EQ_INT(mft_continue_problem(&pb, 0.5, p.pt[p.count - 1].x, &o, &b), MFT_OK);
    EXPECT_EQ_INT(b.nfold, 2);
    EXPECT_NEAR(b.pt[b.count - 1].lambda, -0.1, 1e-12);
    EXPECT_NEAR(b.pt[b.count - 1].x[0], -0.1 / 0.9, 1e-9);
    for (i = 0, nf = 0; i < b.count; ++i)
        if (b.pt[i].kind == MFT_PT_FOLD) { EXPECT_NEAR(b.pt[i].lambda, nf == 0 ? F2 : F1, 1e-8); ++nf; }
    mft_path_free(&b);
    /* bounded in steps: the history up to the bound of steps is kept */
    o.direction = 1; o.max_steps = 5;
    EXPECT_EQ_INT(mft_continue_problem(&pb, 0.0, &x0, &o, &p), MFT_OK);
    EXPECT_EQ_INT(p.stop, MFT_STOP_STEPS);
    EXPECT_TRUE(p.count >= 6);
    /* capacity: kept and reported */
    {
        mft_path s;
        o.max_steps = 0;
        mft_path_alloc(&s, 1, 4, NULL);
        EXPECT_EQ_INT(mft_continue_problem(&pb, 0.0, &x0, &o, &s), MFT_ERR_CAPACITY);
        EXPECT_EQ_INT(s.count, 4);
        EXPECT_EQ_INT(s.stop, MFT_STOP_CAPACITY);
        mft_path_free(&s);
    }
    /* bad options: an error, not a default */
    o = mft_cont_opts_default();
    o.ds = -1.0;
    EXPECT_EQ_INT(mft_continue_problem(&pb, 0.0, &x0, &o, &p), MFT_ERR_ARG);
    o.ds = 0.0; o.tol_res = NAN;
    EXPECT_EQ_INT(mft_continue_problem(&pb, 0.0, &x0, &o, &p), MFT_ERR_NONFINITE);
    EXPECT_EQ_INT(mft_continue_problem(NULL, 0.0, &x0, NULL, &p), MFT_ERR_ARG);
    mft_path_free(&p);
}

static void test_chain(void)
{
    mft_cont_problem pb;
    mft_cont_opts o = mft_cont_opts_default();
    mft_path p;
    double x0[2] = {0.0, 0.0}, l1 = law1.brk[0], l2 = law1.brk[1], s = 1.5, worst = 0.0;
    /* limit points in path order (F, w1, w2), derived from the law: along
     * the path dF = k1 dw1 = k2 dw2, so when fold i crosses a kink where
     * its slope changes sign it keeps moving the same way, F turns and the
     * other fold reverses. Starting up from 0: fold 1 peaks (0.18), reaches
     * l2 (-0.04), fold 2 peaks (0.27, fold 1 retreating on segment 3),
     * fold 1 re-enters its falling segment at l2 (-0.04) and leaves it at
     * l1 (0.18) with fold 2 still falling, fold 2 reaches l2 (-0.06), then
     * fold 1 crosses its falling segment once more (0.18, -0.04) and both
     * stiffen on segment 3. */
    double f1l2 = mft_law_force(&law1, l2), F[8], w1[8], w2[8];
    int i, nf = 0;
    TEST_SECTION("two-fold chain under force: eight limit points from the law");
    F[0] = 0.9 * l1;  w1[0] = l1;                           w2[0] = w_on_segment(&law2, 0, F[0]);
    F[1] = f1l2;      w1[1] = l2;                           w2[1] = w_on_segment(&law2, 0, F[1]);
    F[2] = s * F[0];  w1[2] = w_on_segment(&law1, 2, F[2]); w2[2] = l1;
    F[3] = f1l2;      w1[3] = l2;                           w2[3] = w_on_segment(&law2, 1, F[3]);
    F[4] = F[0];      w1[4] = l1;                           w2[4] = w_on_segment(&law2, 1, F[4]);
    F[5] = s * f1l2;  w1[5] = w_on_segment(&law1, 0, F[5]); w2[5] = l2;
    F[6] = F[0];      w1[6] = l1;                           w2[6] = w_on_segment(&law2, 2, F[6]);
    F[7] = f1l2;      w1[7] = l2;                           w2[7] = w_on_segment(&law2, 2, F[7]);
    memset(&pb, 0, sizeof pb);
    pb.nx = pb.nq = 2;
    pb.residual = res_chain;
    pb.h_lambda = 1.0;
    o.ds = 0.05; o.lambda_min = -0.2; o.lambda_max = 0.6;
    mft_path_alloc(&p, 2, 800, NULL);
    EXPECT_EQ_INT(mft_continue_problem(&pb, 0.0, x0, &o, &p), MFT_OK);
    EXPECT_EQ_INT(p.nfold, 8);
    for (i = 0; i < p.count; ++i) {
        const mft_path_point *q = &p.pt[i];
        worst = fmax(worst, fmax(fabs(q->lambda - mft_law_force(&law1, q->x[0])), fabs(q->lambda - mft_law_force(&law2, q->x[1]))));
        if (q->kind == MFT_PT_FOLD && nf < 8) {
            printf("   fold %d: F = %.12f (law %.4f), w = (%.10f, %.10f), law (%.10f, %.10f), nneg %d\n", nf, q->lambda, F[nf],
                   q->x[0], q->x[1], w1[nf], w2[nf], q->nneg);
            EXPECT_NEAR(q->lambda, F[nf], 1e-8);
            EXPECT_NEAR(q->x[0], w1[nf], 1e-8);
            EXPECT_NEAR(q->x[1], w2[nf], 1e-8);
            ++nf;
        }
    }
    /* between the first two folds one fold is on its falling segment */
    for (i = 0; i < p.count; ++i)
        if (p.pt[i].kind == MFT_PT_REGULAR) {
            int neg = (mft_law_stiffness(&law1, p.pt[i].x[0]) < 0.0) + (mft_law_stiffness(&law2, p.pt[i].x[1]) < 0.0);
            if (p.pt[i].nneg != neg) { EXPECT_EQ_INT(p.pt[i].nneg, neg); break; }
        }
    printf("   %d points, max residual %.2e\n", p.count, worst);
    EXPECT_TRUE(worst < 1e-9);
    mft_path_free(&p);
}

static void test_symmetric_branch(void)
{
    mft_cont_problem pb;
    mft_cont_opts o = mft_cont_opts_default();
    mft_path p;
    double x0[3] = {0.0, 0.0, 0.0}, l1 = law1.brk[0];
    int i, nb = 0;
    TEST_SECTION("symmetric two-fold chain under displacement: branch point where the reduced Hessian turns indefinite");
    memset(&pb, 0, sizeof pb);
    pb.nx = 3; pb.nq = 2;
    pb.residual = res_sym;
    pb.h_lambda = 1.0;
    o.ds = 0.05; o.lambda_min = -0.1; o.lambda_max = 1.0;
    mft_path_alloc(&p, 3, 400, NULL);
    EXPECT_EQ_INT(mft_continue_problem(&pb, 0.0, x0, &o, &p), MFT_OK);
    EXPECT_EQ_INT(p.nfold, 0); /* u never turns on the symmetric branch */
    EXPECT_TRUE(p.nbranch >= 1);
    for (i = 0; i < p.count; ++i) {
        const mft_path_point *q = &p.pt[i];
        EXPECT_TRUE(fabs(q->x[0] - q->x[1]) < 1e-9 || i == 0); /* stays symmetric */
        if (q->kind == MFT_PT_BRANCH && nb++ == 0) {
            printf("   branch point at u = %.12f (law 2 l1 = %.3f), F = %.12f (law %.3f), nneg %d -> %d, min eig %.3f\n",
                   q->lambda, 2 * l1, q->x[2], 0.9 * l1, p.pt[i - 1].nneg, q->nneg, q->min_eig);
            EXPECT_NEAR(q->lambda, 2.0 * l1, 1e-8);
            EXPECT_NEAR(q->x[2], 0.9 * l1, 1e-8);
            EXPECT_EQ_INT(p.pt[i - 1].nneg, 0);
            EXPECT_EQ_INT(q->nneg, 1);
            EXPECT_TRUE(p.pt[i - 1].min_eig > 0.0 && q->min_eig < 0.0);
            EXPECT_NEAR(q->min_eig, -0.2, 1e-9); /* (f' + f')/2 on the falling segment */
        }
    }
    /* dR/du given by the problem instead of differenced: the same path */
    {
        mft_path p2;
        double dmax = 0.0;
        pb.dlambda = dl_sym;
        mft_path_alloc(&p2, 3, 400, NULL);
        EXPECT_EQ_INT(mft_continue_problem(&pb, 0.0, x0, &o, &p2), MFT_OK);
        EXPECT_EQ_INT(p2.count, p.count);
        EXPECT_EQ_INT(p2.nbranch, p.nbranch);
        for (i = 0; i < p.count && i < p2.count; ++i) {
            dmax = fmax(dmax, fabs(p2.pt[i].lambda - p.pt[i].lambda));
            EXPECT_EQ_INT(p2.pt[i].kind, p.pt[i].kind);
        }
        printf("   with dR/du given: %d points, max |du| against the differenced path %.2e\n", p2.count, dmax);
        EXPECT_TRUE(dmax < 1e-10);
        mft_path_free(&p2);
    }
    mft_path_free(&p);
}

static int n_circ_open(const mft_model *M, const double *q)
{
    int bits[2 * MFT_MAX_MODULES], nb = mft_fold_states(M, q, bits), i, n = 0;
    for (i = 1; i < nb; i += 2) n += bits[i];
    return n;
}

/* Potential energy (internal + external) and stability of x at Fz. */
static double tc_energy_at(const mft_model *M, double Fz, const double *x, int *stable)
{
    mft_load L;
    mft_energies e;
    mft_stability_info si;
    memset(&L, 0, sizeof L);
    L.Fz = Fz;
    mft_energies_eval(M, &L, x, &e);
    *stable = mft_stability(M, &L, x, &si, NULL, NULL) == MFT_OK ? si.stable : -1;
    return e.total;
}

/* max |q_a - q_b| */
static double tc_qdist(const mft_model *M, const double *a, const double *b)
{
    double d = 0.0;
    int i;
    for (i = 0; i < M->nq; ++i) d = fmax(d, fabs(a[i] - b[i]));
    return d;
}

/* The jump target xt at Ft from the limit point kf of path p: stable, lower
 * in energy than the limit state at the same load, the state the force ramp
 * h reaches after its snap (record `snap`, the target branch continued up
 * to its load), and the target branch unloaded turns at a return limit
 * point below the snap load whose jump lands back on the loading branch
 * (the start state's branch). */
static void check_jump_and_loop(const mft_model *M, const mft_cont_param *par, const mft_path *p, int kf, const double *xt,
                                double Ft, const mft_history *h, int snap)
{
    mft_cont_opts o = mft_cont_opts_default();
    mft_path t;
    double Ef, Et, xr[TC_MAXX], Fr = 0.0, Fback = 0.0, d = HUGE_VAL;
    int sf, stt, i, kr = -1, nx = p->nx, sr;
    Ef = tc_energy_at(M, Ft, p->pt[kf].x, &sf);
    Et = tc_energy_at(M, Ft, xt, &stt);
    printf("   jump at F = %.9f N: %d -> %d circular folds open, uz %.4f -> ", Ft, n_circ_open(M, p->pt[kf].x), n_circ_open(M, xt),
           p->pt[kf].end_uz);
    {
        mft_end e;
        mft_end_outputs(M, xt, &e);
        printf("%.4f mm, energy %.6f -> %.6f N mm, stable %d\n", e.uz, Ef, Et, stt);
    }
    EXPECT_NEAR(Ft, p->pt[kf].lambda, 1e-5 * p->pt[kf].lambda);
    EXPECT_EQ_INT(stt, 1);
    EXPECT_TRUE(Et < Ef - 1e-3);
    EXPECT_TRUE(n_circ_open(M, xt) > n_circ_open(M, p->pt[kf].x));
    /* the target branch, loaded to the ramp's first record after the snap
     * and unloaded to its return limit point */
    mft_path_alloc(&t, nx, 600, NULL);
    o.ds = 0.01; o.lambda_min = -1.0; o.lambda_max = h->rec[snap].load.Fz; o.max_steps = 300;
    EXPECT_EQ_INT(mft_continue(M, par, Ft, xt, &o, &t), MFT_OK);
    EXPECT_EQ_INT(t.stop, MFT_STOP_BOUND);
    d = tc_qdist(M, t.pt[t.count - 1].x, h->rec[snap].x);
    printf("   target branch at the ramp's %.4f N: max |q - q_ramp| = %.2e\n", h->rec[snap].load.Fz, d);
    EXPECT_TRUE(d < 1e-6);
    o.direction = -1;
    EXPECT_EQ_INT(mft_continue(M, par, Ft, xt, &o, &t), MFT_OK);
    for (i = 1; i < t.count; ++i) if (t.pt[i].kind == MFT_PT_FOLD) { kr = i; Fr = t.pt[i].lambda; break; }
    EXPECT_TRUE(kr > 0);
    if (kr > 0) {
        for (i = 0; i < kr; ++i) EXPECT_EQ_INT(t.pt[i].stable, 1); /* stable down to it */
        EXPECT_EQ_INT(mft_cont_jump(M, par, &t, kr, 0.0, xr, &Fback), MFT_OK);
        /* the loading branch (the start state's branch) unloaded to Fback */
        {
            mft_cont_opts o2 = mft_cont_opts_default();
            mft_path q;
            mft_path_alloc(&q, nx, 400, NULL);
            o2.ds = 0.01; o2.lambda_min = Fback; o2.lambda_max = 1.0; o2.max_steps = 300; o2.direction = -1;
            d = HUGE_VAL;
            if (mft_continue(M, par, p->pt[0].lambda, p->pt[0].x, &o2, &q) == MFT_OK && q.stop == MFT_STOP_BOUND)
                d = tc_qdist(M, q.pt[q.count - 1].x, xr);
            mft_path_free(&q);
        }
        (void)tc_energy_at(M, Fback, xr, &sr);
        printf("   hysteresis: snap up at %.6f N, the target branch turns back at %.6f N and jumps to %d open circular folds"
               " (stable %d, %.2e from the loading branch)\n", p->pt[kf].lambda, Fr, n_circ_open(M, xr), sr, d);
        EXPECT_TRUE(Fr < p->pt[kf].lambda - 0.1); /* a loop, not a reversible path */
        EXPECT_EQ_INT(sr, 1);
        EXPECT_EQ_INT(n_circ_open(M, xr), 0);
        EXPECT_TRUE(d < 1e-6);
    }
    mft_path_free(&t);
}

static void test_mft_snap(void)
{
    mft_model M;
    mft_cont_param par;
    mft_cont_opts o = mft_cont_opts_default();
    mft_path p;
    mft_qs_opts qo;
    mft_history h;
    mft_law c;
    double x[TC_MAXX], Ffold = 0.0, Flaw, xt[TC_MAXX], Ft = 0.0;
    int nx, i, kf = -1, s, snap = -1;
    TEST_SECTION("Table S1 MFT: snap force from the limit point = the force ramp's bracket; jump target");
    tc_model(&M, 6, NULL, NULL, 0);
    mft_law_table_s1_circ(&c);
    Flaw = mft_law_force(&c, c.brk[0]) * M.H;
    nx = mft_model_nx(&M, MFT_CONTROL_FORCE);
    EXPECT_EQ_INT(mft_reference(&M, MFT_CONTROL_FORCE, x, NULL), MFT_OK);
    memset(&par, 0, sizeof par);
    par.kind = MFT_PARAM_FZ;
    o.ds = 0.02; o.lambda_min = -0.5 * Flaw; o.lambda_max = 1.5 * Flaw; o.max_steps = 200;
    mft_path_alloc(&p, nx, 400, NULL);
    EXPECT_TRUE(mft_continue(&M, &par, 0.0, x, &o, &p) == MFT_OK || p.stop == MFT_STOP_STEPS);
    for (i = 0; i < p.count; ++i) if (p.pt[i].kind == MFT_PT_FOLD) { kf = i; Ffold = p.pt[i].lambda; break; }
    EXPECT_TRUE(kf > 0);
    if (kf <= 0) { mft_path_free(&p); return; }
    printf("   first limit point: F = %.9f N (f(l1) H = %.6f), stable before: %d, after: nneg %d\n", Ffold, Flaw,
           p.pt[kf - 1].stable, p.pt[kf].nneg);
    /* a uniform connector would snap at f(l1) H; the clamped chain's
     * connectors open unevenly, so the limit point lies below it */
    EXPECT_TRUE(Ffold > 0.5 * Flaw && Ffold <= Flaw * (1.0 + 1e-9));
    EXPECT_EQ_INT(p.pt[kf - 1].stable, 1);
    EXPECT_EQ_INT(p.pt[kf].nneg, 1);
    for (i = 1; i < kf; ++i) EXPECT_TRUE(p.pt[i].lambda >= p.pt[i - 1].lambda); /* loading up to it */
    /* the force ramp brackets it: 1 mN steps over 60 mN around it (record 0
     * at the start load) */
    memset(&qo, 0, sizeof qo);
    qo.nsteps = 60;
    qo.load_start.Fz = floor(Ffold * 100.0) / 100.0 - 0.02;
    qo.load_end.Fz = qo.load_start.Fz + 0.06;
    mft_history_alloc(&h, &M, MFT_CONTROL_FORCE, qo.nsteps + 1);
    /* the ramp relaxes through the snaps (a step cut to its floor is
     * relaxed with a long budget) and reaches its end */
    EXPECT_EQ_INT(mft_quasistatic(&M, &qo, &h, NULL), MFT_OK);
    EXPECT_EQ_INT(h.count, qo.nsteps + 1);
    for (s = 0; s < h.count; ++s) if (n_circ_open(&M, h.rec[s].x) > 0) { snap = s; break; }
    EXPECT_TRUE(snap > 0);
    if (snap > 0) {
        printf("   ramp: closed at %.4f N, snapped at %.4f N\n", h.rec[snap - 1].load.Fz, h.rec[snap].load.Fz);
        EXPECT_TRUE(h.rec[snap - 1].load.Fz < Ffold && Ffold <= h.rec[snap].load.Fz);
    }
    /* the jump from the limit point (mft_cont_jump): a stable state of
     * lower potential energy at the limit load, on the branch the ramp
     * lands on after the snap, and whose own return limit point closes the
     * hysteresis loop */
    EXPECT_EQ_INT(mft_cont_jump(&M, &par, &p, kf, 0.0, xt, &Ft), MFT_OK);
    if (snap > 0) check_jump_and_loop(&M, &par, &p, kf, xt, Ft, &h, snap);
    EXPECT_EQ_INT(mft_cont_jump(&M, &par, &p, 0, 0.0, xt, &Ft), MFT_ERR_ARG); /* not a fold */
    mft_history_free(&h);
    mft_path_free(&p);
}

/* The Table S1 MFT under displacement traced forward from uz = 0.02 to 0.8
 * mm (ds 0.05) into p (200 points allocated): the path two sections share.
 * x holds the reference state; returns nx. */
static int tc_disp_path(mft_model *M, mft_cont_param *par, mft_cont_opts *o, double *x, mft_path *p)
{
    int nx;
    tc_model(M, 6, NULL, NULL, 0);
    nx = mft_model_nx(M, MFT_CONTROL_DISP);
    EXPECT_EQ_INT(mft_reference(M, MFT_CONTROL_DISP, x, NULL), MFT_OK);
    memset(par, 0, sizeof *par);
    par->kind = MFT_PARAM_UZ;
    o->ds = 0.05; o->lambda_min = 0.02; o->lambda_max = 0.8;
    mft_path_alloc(p, nx, 200, NULL);
    EXPECT_EQ_INT(mft_continue(M, par, 0.02, x, o, p), MFT_OK);
    return nx;
}

static void test_mft_forward_back(void)
{
    mft_model M;
    mft_cont_param par;
    mft_cont_opts o = mft_cont_opts_default();
    mft_path p, b;
    double x[TC_MAXX], d = 0.0;
    int nx, i;
    TEST_SECTION("Table S1 MFT under displacement: forward to 0.8 mm and back returns to the same state");
    nx = tc_disp_path(&M, &par, &o, x, &p);
    mft_path_alloc(&b, nx, 200, NULL);
    EXPECT_EQ_INT(p.stop, MFT_STOP_BOUND);
    o.direction = -1;
    EXPECT_EQ_INT(mft_continue(&M, &par, 0.8, p.pt[p.count - 1].x, &o, &b), MFT_OK);
    EXPECT_EQ_INT(b.stop, MFT_STOP_BOUND);
    EXPECT_NEAR(b.pt[b.count - 1].lambda, 0.02, 1e-12);
    for (i = 0; i < nx; ++i) d = fmax(d, fabs(b.pt[b.count - 1].x[i] - p.pt[0].x[i]));
    printf("   %d points out, %d back; max |x_back - x_start| = %.2e; end reaction %.6f N at uz %.4f mm\n", p.count, b.count,
           d, p.pt[p.count - 1].reaction, p.pt[p.count - 1].end_uz);
    EXPECT_TRUE(d < 1e-8);
    EXPECT_NEAR(p.pt[p.count - 1].end_uz, 0.8, 1e-9); /* the constraint holds */
    for (i = 0; i < p.count; ++i) EXPECT_EQ_INT(p.pt[i].stable, 1);
    /* no stability and no contact events: the same points, nothing classified */
    o.direction = 1; o.no_stability = 1; o.no_contact = 1;
    EXPECT_EQ_INT(mft_continue(&M, &par, 0.02, x, &o, &b), MFT_OK);
    EXPECT_EQ_INT(b.count, p.count);
    d = 0.0;
    for (i = 0; i < b.count && i < p.count; ++i) {
        int j;
        for (j = 0; j < nx; ++j) d = fmax(d, fabs(b.pt[i].x[j] - p.pt[i].x[j]));
        EXPECT_EQ_INT(b.pt[i].stable, -1);
        EXPECT_EQ_INT(b.pt[i].nneg, -1);
        EXPECT_EQ_INT(b.pt[i].nactive, -1);
        EXPECT_TRUE(p.pt[i].nactive >= 0);
    }
    printf("   unclassified run: %d points, max |x - x_classified| = %.2e\n", b.count, d);
    EXPECT_TRUE(d < 1e-12);
    mft_path_free(&p);
    mft_path_free(&b);
}

/* mft_cont_solve (the corrector at fixed uz) returns a traced point from a
 * perturbed start; each point's classification (whose reduced Hessian uses
 * the corrector's Jacobian at the point) equals mft_stability there; a start
 * far from any equilibrium is given up within the corrector's 6-iteration
 * rule; bad input is refused. */
static void test_mft_cont_solve(void)
{
    mft_model M;
    mft_cont_param par;
    mft_cont_opts o = mft_cont_opts_default(), so = mft_cont_opts_default();
    mft_path p;
    double x[TC_MAXX], y[TC_MAXX], d = 0.0, r[TC_MAXX], rn = 0.0;
    int nx, i, k, it = -1, same = 0;
    TEST_SECTION("mft_cont_solve: the path corrector at fixed uz; point stability equals mft_stability");
    nx = tc_disp_path(&M, &par, &o, x, &p);
    k = p.count / 2;
    memcpy(y, p.pt[k].x, sizeof(double) * (size_t)nx);
    for (i = 0; i < M.nq; ++i) y[i] += 1e-3 * ((i % 3) - 1.0);
    so.tol_res = 1e-11;
    EXPECT_EQ_INT(mft_cont_solve(&M, &par, p.pt[k].lambda, y, &so, &it), MFT_OK);
    for (i = 0; i < M.nq; ++i) d = fmax(d, fabs(y[i] - p.pt[k].x[i]));
    {
        mft_load ld;
        memset(&ld, 0, sizeof ld);
        ld.control = MFT_CONTROL_DISP;
        ld.uz = p.pt[k].lambda;
        EXPECT_EQ_INT(mft_residual(&M, &ld, y, r, NULL), MFT_OK);
        for (i = 0; i < nx; ++i) rn = fmax(rn, fabs(r[i]));
    }
    printf("   point %d at uz %.4f mm: corrected in %d iterations, |R| %.2e, max |q - q_path| %.2e\n", k, p.pt[k].lambda, it,
           rn, d);
    EXPECT_TRUE(it >= 1 && it <= 6);
    EXPECT_TRUE(rn < 1e-11);
    EXPECT_TRUE(d < 1e-7);
    for (k = 0; k < p.count; ++k) {
        mft_load ld;
        mft_stability_info si;
        memset(&ld, 0, sizeof ld);
        ld.control = MFT_CONTROL_DISP;
        ld.uz = p.pt[k].lambda;
        EXPECT_EQ_INT(mft_stability(&M, &ld, p.pt[k].x, &si, NULL, NULL), MFT_OK);
        same += si.min_eig == p.pt[k].min_eig && si.stable == p.pt[k].stable && si.nactive == p.pt[k].nactive &&
                si.ndof == p.pt[k].ndof;
    }
    printf("   %d of %d points: min_eig, stable, ndof, nactive equal to mft_stability's\n", same, p.count);
    EXPECT_EQ_INT(same, p.count);
    /* a start with every coordinate at -+0.2 at uz = 4 mm: the corrector
     * (no line search) is still above 1e-4 after 6 iterations and gives up
     * there; mft_newton's line search reaches an equilibrium */
    for (i = 0; i < M.nq; ++i) y[i] = 0.2 * ((i % 2) ? 1.0 : -1.0);
    for (i = M.nq; i < nx; ++i) y[i] = 0.0;
    memcpy(x, y, sizeof(double) * (size_t)nx);
    so.max_iter = 40;
    k = mft_cont_solve(&M, &par, 4.0, y, &so, &it);
    {
        mft_load ld;
        mft_newton_opts no = mft_newton_opts_default();
        mft_solve_info inf;
        memset(&ld, 0, sizeof ld);
        ld.control = MFT_CONTROL_DISP;
        ld.uz = 4.0;
        no.relax = 0; no.no_fallback = 1; no.max_iter = 40;
        EXPECT_EQ_INT(mft_newton(&M, &ld, x, &no, &inf, NULL), MFT_OK);
        printf("   start at -+0.2 rad/mm, uz 4 mm: mft_cont_solve code %d after %d iterations; mft_newton converges in %d\n", k,
               it, inf.iterations);
    }
    EXPECT_EQ_INT(k, MFT_ERR_NOT_CONVERGED);
    EXPECT_EQ_INT(it, 6);
    EXPECT_EQ_INT(mft_reference(&M, MFT_CONTROL_DISP, x, NULL), MFT_OK);
    EXPECT_EQ_INT(mft_cont_solve(&M, &par, 0.5, NULL, &so, &it), MFT_ERR_ARG);
    EXPECT_EQ_INT(mft_cont_solve(&M, &par, NAN, x, &so, &it), MFT_ERR_NONFINITE);
    so.max_iter = -1;
    EXPECT_EQ_INT(mft_cont_solve(&M, &par, 0.5, x, &so, &it), MFT_ERR_ARG);
    mft_path_free(&p);
}

static void test_mft_branch_switch(void)
{
    mft_model M;
    mft_cont_param par;
    mft_cont_opts o = mft_cont_opts_default();
    mft_path p, q;
    double x[TC_MAXX], r[TC_MAXX];
    int nx, i, k, kb = -1, nopen = 0, worst_ok = 1;
    TEST_SECTION("Table S1 MFT under displacement: branch point of the symmetric path, switched onto the branch one connector opens");
    tc_model(&M, 6, NULL, NULL, 0);
    nx = mft_model_nx(&M, MFT_CONTROL_DISP);
    EXPECT_EQ_INT(mft_reference(&M, MFT_CONTROL_DISP, x, NULL), MFT_OK);
    memset(&par, 0, sizeof par);
    par.kind = MFT_PARAM_UZ;
    o.ds = 0.05; o.lambda_min = 0.02; o.lambda_max = 3.0;
    mft_path_alloc(&p, nx, 400, NULL);
    mft_path_alloc(&q, nx, 400, NULL);
    EXPECT_EQ_INT(mft_continue(&M, &par, 0.02, x, &o, &p), MFT_OK);
    for (i = 0; i < p.count; ++i) if (p.pt[i].kind == MFT_PT_BRANCH) { kb = i; break; }
    EXPECT_TRUE(kb > 0);
    if (kb <= 0) { mft_path_free(&p); mft_path_free(&q); return; }
    EXPECT_EQ_INT(mft_continue_branch(&M, &par, &p, 0, 1, &o, &q), MFT_ERR_ARG); /* point 0 is not a branch point */
    o.max_steps = 40;
    EXPECT_TRUE(mft_continue_branch(&M, &par, &p, kb, -1, &o, &q) == MFT_OK);
    EXPECT_TRUE(q.count > 10);
    for (k = 1; k < q.count; ++k) {
        mft_load L;
        double mx = 0.0;
        memset(&L, 0, sizeof L);
        L.control = MFT_CONTROL_DISP;
        L.uz = q.pt[k].lambda;
        mft_residual(&M, &L, q.pt[k].x, r, NULL);
        for (i = 0; i < nx; ++i) mx = fmax(mx, fabs(r[i]));
        if (mx > 1e-8) worst_ok = 0;
        /* off the traced path: p's state at the same uz, corrected, differs */
        for (i = 0; i + 1 < p.count; ++i) {
            double a = p.pt[i].lambda, b = p.pt[i + 1].lambda, t, y[TC_MAXX], d = 0.0;
            mft_solve_info inf;
            int j;
            if ((a - L.uz) * (b - L.uz) > 0.0 || a == b) continue;
            t = (L.uz - a) / (b - a);
            for (j = 0; j < nx; ++j) y[j] = p.pt[i].x[j] + t * (p.pt[i + 1].x[j] - p.pt[i].x[j]);
            if (mft_newton(&M, &L, y, NULL, &inf, NULL) != MFT_OK) continue;
            for (j = 0; j < M.nq; ++j) d = fmax(d, fabs(y[j] - q.pt[k].x[j]));
            if (d > 1e-4) { ++nopen; break; }
        }
    }
    printf("   branch point at uz = %.6f mm, F = %.6f N; switched path: %d points, %d off the traced path\n", p.pt[kb].lambda,
           p.pt[kb].reaction, q.count, nopen);
    EXPECT_TRUE(worst_ok);
    EXPECT_TRUE(nopen > 0);
    mft_path_free(&p);
    mft_path_free(&q);
}

static void test_qs_step_control(void)
{
    mft_model M;
    mft_qs_opts o;
    mft_history h;
    double r[TC_MAXX], mx = 0.0;
    int s, i, cut = 0;
    TEST_SECTION("quasi-static step control: a failed step is cut, record 0 is at the start load");
    tc_model(&M, 6, NULL, NULL, 0);
    memset(&o, 0, sizeof o);
    o.nsteps = 2;
    o.load_end.Fz = 1.0;
    o.newton.max_iter = 6;      /* too few for a 0.5 N step, enough for its parts */
    o.newton.no_fallback = 1;
    mft_history_alloc(&h, &M, MFT_CONTROL_FORCE, 3);
    o.no_cut = 1;
    EXPECT_TRUE(mft_quasistatic(&M, &o, &h, NULL) != MFT_OK);
    EXPECT_EQ_INT(h.failed_step, 1);
    EXPECT_EQ_INT(h.count, 1); /* the reference is kept */
    o.no_cut = 0;
    EXPECT_EQ_INT(mft_quasistatic(&M, &o, &h, NULL), MFT_OK);
    EXPECT_EQ_INT(h.count, 3);
    for (s = 0; s < h.count; ++s) {
        mft_residual(&M, &h.rec[s].load, h.rec[s].x, r, NULL);
        for (i = 0; i < h.nx; ++i) mx = fmax(mx, fabs(r[i]));
        if (h.rec[s].substeps > 1) ++cut;
    }
    printf("   cut steps: %d of 2 (substeps %d, %d); max residual %.2e\n", cut, h.rec[1].substeps, h.rec[2].substeps, mx);
    EXPECT_TRUE(cut >= 1);
    EXPECT_TRUE(mx < 1e-8);
    EXPECT_NEAR(h.rec[2].load.Fz, 1.0, 1e-15);
    o.max_cuts = 1; /* the floor reached: stops, history kept */
    EXPECT_TRUE(mft_quasistatic(&M, &o, &h, NULL) != MFT_OK);
    EXPECT_TRUE(h.count >= 1 && h.failed_step >= 1);
    mft_history_free(&h);
    /* a force ramp through the snaps of the Table S1 tube (0.02 N steps to
     * 3 N): each step cut to its floor past a limit point is relaxed, every
     * record is a stable equilibrium at its load */
    {
        int nst = 0, njump = 0;
        memset(&o, 0, sizeof o);
        o.nsteps = 150; o.load_end.Fz = 3.0; o.stability = 1;
        mft_history_alloc(&h, &M, MFT_CONTROL_FORCE, o.nsteps + 1);
        EXPECT_EQ_INT(mft_quasistatic(&M, &o, &h, NULL), MFT_OK);
        EXPECT_EQ_INT(h.count, 151);
        for (s = 0, mx = 0.0; s < h.count; ++s) {
            mft_residual(&M, &h.rec[s].load, h.rec[s].x, r, NULL);
            for (i = 0; i < h.nx; ++i) mx = fmax(mx, fabs(r[i]));
            nst += h.rec[s].stable == 1;
            if (s > 0 && h.rec[s].end.uz - h.rec[s - 1].end.uz > 0.3) ++njump;
        }
        printf("   ramp to 3 N: %d records, %d stable, %d snaps, max residual %.2e, end uz %.4f mm\n", h.count, nst, njump, mx,
               h.rec[h.count - 1].end.uz);
        EXPECT_EQ_INT(nst, h.count);
        EXPECT_TRUE(njump >= 2);
        EXPECT_TRUE(mx < 1e-8);
        mft_history_free(&h);
    }
    /* record 0 of ramps that start loaded: an equilibrium at its own load */
    {
        int ctl;
        for (ctl = 0; ctl < 2; ++ctl) {
            memset(&o, 0, sizeof o);
            o.nsteps = 4;
            o.load_start.control = o.load_end.control = ctl;
            if (ctl == MFT_CONTROL_FORCE) { o.load_start.Fz = 0.6; o.load_end.Fz = 0.8; }
            else { o.load_start.uz = 0.5; o.load_end.uz = 0.7; }
            mft_history_alloc(&h, &M, ctl, 5);
            EXPECT_EQ_INT(mft_quasistatic(&M, &o, &h, NULL), MFT_OK);
            mft_residual(&M, &h.rec[0].load, h.rec[0].x, r, NULL);
            for (i = 0, mx = 0.0; i < h.nx; ++i) mx = fmax(mx, fabs(r[i]));
            printf("   %s start: record 0 residual %.2e, end uz %.6f\n", ctl ? "displacement" : "force", mx, h.rec[0].end.uz);
            EXPECT_TRUE(mx < 1e-8);
            if (ctl == MFT_CONTROL_DISP) EXPECT_NEAR(h.rec[0].end.uz, 0.5, 1e-8);
            else EXPECT_NEAR(h.rec[0].end.reaction, 0.6, 1e-15);
            mft_history_free(&h);
        }
    }
}

/* The LU of the bordered systems (mft__lu_factor_amax over the non-zeros;
 * for n <= 64 through bit masks of each row's and column's pattern, kept
 * through the interchanges and the fill): bit for bit the textbook
 * elimination with partial pivoting (the first row of largest |entry| in
 * the column, the diagonal first), b eliminated as an extra column, then
 * back substitution over every column, on sparse matrices with a full last
 * row and column (a bordered Jacobian), entries from a small set (ties
 * between pivot candidates) and zero diagonals (interchanges, fill). */
static unsigned tl_rng(unsigned *s) { *s = *s * 1103515245u + 12345u; return (*s >> 8) & 0xffffu; }
static int tl_textbook(int n, double *A, double *b, int *piv)
{
    int i, j, k;
    double amax = 0.0;
    for (i = 0; i < n * n; ++i) if (fabs(A[i]) > amax) amax = fabs(A[i]);
    for (k = 0; k < n; ++k) {
        int p = k;
        double best = fabs(A[k * n + k]);
        for (i = k + 1; i < n; ++i) if (fabs(A[i * n + k]) > best) { best = fabs(A[i * n + k]); p = i; }
        piv[k] = p;
        if (!(best > 1e-14 * amax)) return -1; /* mft_lu_solve's singularity test */
        for (j = k; j < n; ++j) { double t = A[k * n + j]; A[k * n + j] = A[p * n + j]; A[p * n + j] = t; }
        { double t = b[k]; b[k] = b[p]; b[p] = t; }
        for (i = k + 1; i < n; ++i) {
            double f = A[i * n + k] / A[k * n + k];
            if (f == 0.0) continue;
            for (j = k + 1; j < n; ++j) A[i * n + j] -= f * A[k * n + j];
            b[i] -= f * b[k];
        }
    }
    for (i = n - 1; i >= 0; --i) {
        double s = b[i];
        for (j = i + 1; j < n; ++j) s -= A[i * n + j] * b[j];
        b[i] = s / A[i * n + i];
    }
    return 0;
}
static void test_lu_patterns(void)
{
    static const int ns[] = {3, 9, 24, 54, 63, 64, 65, 80};
    static const double vals[] = {1.0, -1.0, 0.5, -0.5, 2.0, 0.25, -3.0, 1.5};
    static double A[80 * 80], A2[80 * 80];
    double b[80], b2[80];
    int piv[80], piv2[80], t, c, i, j, same_piv = 0, same_x = 0, swaps = 0, cases = 0, singular_ok = 0, nsing = 0;
    unsigned seed = 12345u;
    for (t = 0; t < (int)(sizeof ns / sizeof ns[0]); ++t)
        for (c = 0; c < 12; ++c) {
            int n = ns[t], st1, st2, ok = 1;
            for (i = 0; i < n; ++i) {
                for (j = 0; j < n; ++j) {
                    int dense = i == n - 1 || j == n - 1, near = abs(i - j) <= 2;
                    unsigned r = tl_rng(&seed);
                    A[i * n + j] = (dense || (near && r % 3 != 0) || r % 29 == 0) ? vals[tl_rng(&seed) % 8] * (1.0 + (r % 7) / 8.0) : 0.0;
                }
                if (tl_rng(&seed) % 4 == 0) A[i * n + i] = 0.0; /* an interchange there */
                b[i] = vals[tl_rng(&seed) % 8] + i * 0.125;
            }
            memcpy(A2, A, sizeof(double) * (size_t)n * (size_t)n);
            memcpy(b2, b, sizeof(double) * (size_t)n);
            for (i = 0; i < n; ++i) piv[i] = piv2[i] = -1;
            st1 = mft_lu_solve(n, A, b, piv);
            st2 = tl_textbook(n, A2, b2, piv2);
            ++cases;
            if (st1 != MFT_OK || st2 != 0) { /* singular: both, at the same step */
                ok = st1 == MFT_ERR_SINGULAR && st2 != 0;
                for (i = 0; ok && i < n && piv2[i] >= 0; ++i) ok = piv[i] == piv2[i];
                same_piv += ok; same_x += ok; ++nsing;
                continue;
            }
            for (i = 0; i < n; ++i) { if (piv[i] != piv2[i]) ok = 0; if (piv[i] != i) ++swaps; }
            same_piv += ok;
            ok = 1;
            for (i = 0; i < n; ++i) if (!(b[i] == b2[i])) ok = 0;
            same_x += ok;
        }
    EXPECT_MSG(same_piv == cases, "LU pivots as the textbook's in %d of %d sparse bordered systems", same_piv, cases);
    EXPECT_MSG(same_x == cases, "LU solutions bit for bit the textbook's in %d of %d", same_x, cases);
    EXPECT_MSG(swaps > 10 * cases && nsing < cases / 4, "the systems need interchanges (%d in %d systems; %d singular)", swaps,
               cases, nsing);
    /* a zero column: singular either way */
    for (t = 0; t < 3; ++t) {
        int n = ns[t + 3];
        for (i = 0; i < n * n; ++i) A[i] = (i % 5 == 0) ? 1.0 + i % 3 : 0.0;
        for (i = 0; i < n; ++i) { A[i * n + n / 2] = 0.0; A[i * n + i] += i == n / 2 ? 0.0 : 4.0; b[i] = 1.0; }
        singular_ok += mft_lu_solve(n, A, b, piv) == MFT_ERR_SINGULAR;
    }
    EXPECT_EQ_INT(singular_ok, 3);
}

int main(void)
{
    double k[3] = {0.9, -0.2, 0.6}, b[2] = {0.2, 1.3}, k2[3] = {1.35, -0.3, 0.9};
    printf("test_continuation (mft %s)\n", mft_version());
    mft_law_trilinear(&law1, k, b);
    mft_law_trilinear(&law2, k2, b);
    test_one_fold();
    test_chain();
    test_symmetric_branch();
    test_mft_snap();
    test_mft_forward_back();
    test_mft_cont_solve();
    test_mft_branch_switch();
    test_qs_step_control();
    test_lu_patterns();
    return mft_test_report();
}
