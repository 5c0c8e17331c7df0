/* test_threads.c - "nothing exits, aborts or keeps global state": two
 * different studies run at the same time in two threads (pthreads here, in
 * the test only; the library has no threads and no globals), built with
 * -fsanitize=thread by tests/run_all.sh. Each thread's results must equal,
 * bit for bit, those of the same study run alone first.
 *   study A: the fold-state sweep of a 2-module MFT (S11), then deflated
 *            Newton from its first state;
 *   study B: a quasi-static force ramp of a 3-module MFT with stability,
 *            then a short dynamic run under a force step. */
#include "mft.h"
#include "tests/mft_test.h"
#include <pthread.h>

typedef struct study_a {
    int nstates, st;
    mft_state states[16];
    double xdefl[64];
} study_a;
typedef struct study_b {
    int st_qs, st_dyn, nrec, ndrec;
    double x_last[64], ends[16], dyn_x[64], dyn_T;
} study_b;

static void *run_a(void *p)
{
    study_a *a = (study_a *)p;
    mft_config c = mft_config_default();
    mft_model M;
    mft_sweep_info info;
    mft_solve_info inf;
    c.n_modules = 2;
    memset(a, 0, sizeof *a);
    a->st = mft_model_init(&M, &c, NULL, 0);
    if (a->st != MFT_OK) return NULL;
    if (mft_sweep(&M, NULL, a->states, 16, &a->nstates, NULL, &info, NULL) != MFT_OK) a->nstates = -1;
    if (a->nstates > 0) {
        memcpy(a->xdefl, a->states[0].x, sizeof(double) * (size_t)a->states[0].nx);
        a->xdefl[1] += 0.05;
        (void)mft_newton_deflated(&M, NULL, a->xdefl, a->states[0].x, 1, a->states[0].nx, NULL, &inf, NULL);
    }
    return NULL;
}

static void *run_b(void *p)
{
    study_b *b = (study_b *)p;
    mft_config c = mft_config_default();
    mft_model M;
    mft_history h;
    mft_dyn_history dh;
    mft_qs_opts q = mft_qs_opts_default();
    mft_dyn_opts d = mft_dyn_opts_default();
    int i;
    memset(b, 0, sizeof *b);
    c.n_modules = 3;
    if (mft_model_init(&M, &c, NULL, 0) != MFT_OK) { b->st_qs = -99; return NULL; }
    q.nsteps = 12; q.load_end.Fz = 1.2; q.stability = 1;
    if (mft_history_alloc(&h, &M, MFT_CONTROL_FORCE, 13) != MFT_OK) { b->st_qs = -98; return NULL; }
    b->st_qs = mft_quasistatic(&M, &q, &h, NULL);
    b->nrec = h.count;
    for (i = 0; i < h.count && i < 16; ++i) b->ends[i] = h.rec[i].end.uz;
    memcpy(b->x_last, h.rec[h.count - 1].x, sizeof(double) * (size_t)h.nx);
    mft_history_free(&h);
    d.t_end = 0.004; d.n_out = 4; d.load_end.Fz = 0.4;
    if (mft_dyn_history_alloc(&dh, &M, MFT_CONTROL_FORCE, 5) != MFT_OK) { b->st_dyn = -98; return NULL; }
    b->st_dyn = mft_dynamic(&M, &d, &dh, NULL);
    b->ndrec = dh.count;
    memcpy(b->dyn_x, dh.rec[dh.count - 1].x, sizeof(double) * (size_t)dh.nx);
    b->dyn_T = dh.rec[dh.count - 1].kinetic;
    mft_dyn_history_free(&dh);
    return NULL;
}

static int same_a(const study_a *x, const study_a *y)
{
    int i, ok = x->nstates == y->nstates && x->st == y->st;
    for (i = 0; ok && i < x->nstates; ++i)
        ok = x->states[i].code == y->states[i].code && x->states[i].energy == y->states[i].energy &&
             memcmp(x->states[i].x, y->states[i].x, sizeof(double) * (size_t)x->states[i].nx) == 0;
    return ok && memcmp(x->xdefl, y->xdefl, sizeof x->xdefl) == 0;
}
static int same_b(const study_b *x, const study_b *y)
{
    return x->st_qs == y->st_qs && x->st_dyn == y->st_dyn && x->nrec == y->nrec && x->ndrec == y->ndrec &&
           memcmp(x->x_last, y->x_last, sizeof x->x_last) == 0 && memcmp(x->ends, y->ends, sizeof x->ends) == 0 &&
           memcmp(x->dyn_x, y->dyn_x, sizeof x->dyn_x) == 0 && x->dyn_T == y->dyn_T;
}

static study_a A0, A1, A2;
static study_b B0, B1, B2;

int main(void)
{
    pthread_t t[4];
    TEST_SECTION("two studies in two threads give the sequential results");
    run_a(&A0);
    run_b(&B0);
    EXPECT_TRUE(A0.nstates > 0);
    EXPECT_EQ_INT(B0.st_qs, MFT_OK);
    EXPECT_EQ_INT(B0.st_dyn, MFT_OK);
    EXPECT_EQ_INT(B0.nrec, 13);
    /* A and B at once, then two copies of B at once (shared read-only code, no shared state) */
    EXPECT_EQ_INT(pthread_create(&t[0], NULL, run_a, &A1), 0);
    EXPECT_EQ_INT(pthread_create(&t[1], NULL, run_b, &B1), 0);
    pthread_join(t[0], NULL);
    pthread_join(t[1], NULL);
    EXPECT_TRUE(same_a(&A0, &A1));
    EXPECT_TRUE(same_b(&B0, &B1));
    EXPECT_EQ_INT(pthread_create(&t[2], NULL, run_b, &B2), 0);
    EXPECT_EQ_INT(pthread_create(&t[3], NULL, run_a, &A2), 0);
    pthread_join(t[2], NULL);
    pthread_join(t[3], NULL);
    EXPECT_TRUE(same_a(&A0, &A2));
    EXPECT_TRUE(same_b(&B0, &B2));
    printf("study A: %d stable states; study B: %d + %d records\n", A0.nstates, B0.nrec, B0.ndrec);
    return mft_test_report();
}
