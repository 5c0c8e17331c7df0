/* Tests of the sweep's batch machinery (mft_sweep relaxes a batch of
 * combinations, in parallel when built with OpenMP, and merges them in
 * combination order afterwards):
 *   - every state it keeps is bit for bit the relaxation of its first seed
 *     (mft_sweep_seed + mft_relax_stable run here one at a time), and the
 *     seed counts and combination map agree with those relaxations;
 *   - built with -fopenmp (tests/run_all.sh, OpenMP variant): 1 and 2
 *     threads give the same states, byte for byte.
 *   cc -std=c99 -O2 -I. [-fopenmp] tests/test_parallel.c tests/mft_impl.c -lm */
#include "mft.h"
#include "mft_test.h"
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

static void s11_model(mft_model *M)
{
    mft_config cfg = mft_config_default();
    double kh[3] = {1.3, -1.0, 1.3}, bh[2] = {0.2, 1.3}; /* examples/s11_sweep.c (chosen, not from the SI) */
    char msg[160];
    cfg.n_modules = 4;
    mft_law_trilinear(&cfg.helic_default, kh, bh);
    if (mft_model_init(M, &cfg, msg, sizeof msg) != MFT_OK) { printf("model: %s\n", msg); exit(2); }
}

/* the states against one-at-a-time relaxations of every combination */
static void check_against_serial(const mft_model *M, const mft_state *st, int n, const int *combo)
{
    int nb = 2 * M->N - 1, nc = 1 << nb, c, i, nx = mft_model_nx(M, MFT_CONTROL_FORCE), bad_first = 0, bad_map = 0;
    int *seeds = (int *)calloc((size_t)n, sizeof(int));
    double x[MFT_STATE_MAX_X];
    for (c = 0; c < nc; ++c) {
        mft_stability_info si;
        int rc, resc = 0, stab = 0;
        mft_sweep_seed(M, (unsigned long long)c, x);
        rc = mft_relax_stable(M, NULL, x, NULL, &stab, &si, &resc);
        if (combo[c] < 0) continue;
        /* a combination the sweep mapped to a state relaxed to a stable state */
        if (rc != MFT_OK || !stab) ++bad_map;
        seeds[combo[c]]++;
        if (st[combo[c]].first_seed == c) {
            if (memcmp(st[combo[c]].x, x, sizeof(double) * (size_t)nx) != 0) ++bad_first;
            EXPECT_TRUE(st[combo[c]].min_eig == si.min_eig);
        }
    }
    EXPECT_EQ_INT(bad_first, 0);
    EXPECT_EQ_INT(bad_map, 0);
    for (i = 0; i < n; ++i) EXPECT_EQ_INT(seeds[i], st[i].seeds);
    free(seeds);
}

int main(void)
{
    static mft_state a[256], b[256];
    static int ca[128], cb[128];
    mft_model M;
    mft_sweep_info ia, ib;
    int na = 0, nb = 0, i, same = 1;
    void *ws;
    s11_model(&M);
    TEST_SECTION("S11 sweep (N = 4, 128 combinations): states against one-at-a-time relaxations");
    EXPECT_EQ_INT(mft_sweep(&M, NULL, a, 256, &na, ca, &ia, NULL), MFT_OK);
    EXPECT_EQ_INT(na, 48); /* examples/s11_sweep.c, docs/STUDIES.md (face gaps; 54 under Eq. 15 as written) */
    EXPECT_EQ_INT(ia.ncombos, 128);
    EXPECT_EQ_INT(ia.nconverged + ia.nfailed, 128);
    check_against_serial(&M, a, na, ca);
#ifdef _OPENMP
    TEST_SECTION("OpenMP: 1 thread against 2 threads, byte for byte");
    omp_set_num_threads(1);
    EXPECT_EQ_INT(mft_sweep(&M, NULL, a, 256, &na, ca, &ia, NULL), MFT_OK);
    omp_set_num_threads(2);
    EXPECT_EQ_INT(mft_sweep(&M, NULL, b, 256, &nb, cb, &ib, NULL), MFT_OK);
    printf("   threads available: %d\n", omp_get_max_threads());
#else
    TEST_SECTION("built without OpenMP: a second run, byte for byte");
    EXPECT_EQ_INT(mft_sweep(&M, NULL, b, 256, &nb, cb, &ib, NULL), MFT_OK);
#endif
    EXPECT_EQ_INT(na, nb);
    for (i = 0; i < na && i < nb; ++i) if (memcmp(&a[i], &b[i], sizeof a[i]) != 0) same = 0;
    EXPECT_TRUE(same);
    EXPECT_TRUE(memcmp(ca, cb, sizeof ca) == 0);
    EXPECT_TRUE(memcmp(&ia, &ib, sizeof ia) == 0);
    TEST_SECTION("with a caller workspace (reused across combinations): the same bytes");
    ws = malloc(mft_sweep_workspace_size(&M));
    EXPECT_TRUE(ws != NULL);
    if (ws) {
        EXPECT_EQ_INT(mft_sweep(&M, NULL, b, 256, &nb, cb, &ib, ws), MFT_OK);
        EXPECT_EQ_INT(na, nb);
        for (i = 0, same = 1; i < na && i < nb; ++i) if (memcmp(&a[i], &b[i], sizeof a[i]) != 0) same = 0;
        EXPECT_TRUE(same);
        EXPECT_TRUE(memcmp(ca, cb, sizeof ca) == 0);
        free(ws);
    }
    return mft_test_report();
}
