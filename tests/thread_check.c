/* tests/thread_check.c - thread safety of mft.h, run under ThreadSanitizer by
 * tests/run_all.sh (variant "ThreadSanitizer"; needs POSIX threads).
 *
 * Four threads share one read-only mft_model and run, at the same time,
 * quasi-static force ramps of different lengths (with the stability test
 * of every step) and a state sweep; each result must equal, bit for bit,
 * the same call made alone on the main thread. A data race in the library
 * makes ThreadSanitizer fail the run; a result that differs fails a check.
 * Prints "N passed, N failed". Linked with the ThreadSanitizer build of
 * tests/mft_impl.c (the one implementation of that variant).
 */
#define _POSIX_C_SOURCE 200809L
#include "mft.h"
#include <pthread.h>
#include <stdio.h>
#include <string.h>

#define NT 4
static mft_model M4, M6; /* written before the threads start, then read-only */

typedef struct job {
    int    kind, steps, status, nstates;
    double uz, us, theta;
} job;

static void run_job(job *j)
{
    if (j->kind == 0) {
        mft_history h;
        mft_qs_opts o;
        memset(&o, 0, sizeof o);
        o.nsteps = j->steps;
        o.load_end.Fz = 1.6;
        o.stability = 1;
        if ((j->status = mft_history_alloc(&h, &M6, MFT_CONTROL_FORCE, o.nsteps + 1)) != MFT_OK) return;
        j->status = mft_quasistatic(&M6, &o, &h, NULL);
        j->uz = h.rec[h.count - 1].end.uz; j->us = h.rec[h.count - 1].end.us; j->theta = h.rec[h.count - 1].end.theta;
        mft_history_free(&h);
    } else {
        static mft_state st[128]; /* the one sweep job's (threaded run, then alone) */
        j->status = mft_sweep(&M4, NULL, st, 128, &j->nstates, NULL, NULL, NULL);
    }
}
static void *thread_main(void *arg) { run_job((job *)arg); return NULL; }

int main(void)
{
    mft_config c = mft_config_default();
    double kh[3] = {1.3, -1.0, 1.3}, bh[2] = {0.2, 1.3};
    job par[NT], ref[NT];
    pthread_t t[NT];
    int i, pass = 0, fail = 0;
    if (mft_model_init(&M6, &c, NULL, 0) != MFT_OK) return 1;
    c.n_modules = 4;
    mft_law_trilinear(&c.helic_default, kh, bh);
    if (mft_model_init(&M4, &c, NULL, 0) != MFT_OK) return 1;
    for (i = 0; i < NT; ++i) {
        memset(&par[i], 0, sizeof par[i]);
        par[i].kind = i == NT - 1; /* three ramps and one sweep */
        par[i].steps = 16 + 8 * i;
        ref[i] = par[i];
    }
    for (i = 0; i < NT; ++i)
        if (pthread_create(&t[i], NULL, thread_main, &par[i]) != 0) { printf("pthread_create failed\n0 passed, 1 failed\n"); return 1; }
    for (i = 0; i < NT; ++i) pthread_join(t[i], NULL);
    for (i = 0; i < NT; ++i) {
        run_job(&ref[i]); /* the same job, alone */
        if (par[i].status == MFT_OK && par[i].status == ref[i].status && par[i].uz == ref[i].uz && par[i].us == ref[i].us &&
            par[i].theta == ref[i].theta && par[i].nstates == ref[i].nstates)
            ++pass;
        else {
            ++fail;
            printf("FAIL job %d: status %d/%d, uz %.17g/%.17g, states %d/%d\n", i, par[i].status, ref[i].status, par[i].uz,
                   ref[i].uz, par[i].nstates, ref[i].nstates);
        }
    }
    printf("%d passed, %d failed\n", pass, fail);
    return fail != 0;
}
