/* Iteration counts of the relaxations (mft.h's MFT_RELAX_TRACE hook):
 * include before mft.h with MFT_IMPLEMENTATION; ex_relax_trace_print()
 * writes where the Newton iterations went. Every mft_relax_stable call is
 * split into its first pseudo-transient run ("relax"), the retry's Newton run
 * ("newton") and the retry's relaxation fallback ("fallback"), and counted
 * under the outcome of the call before any perturbation (converged or
 * failed); the perturbed relaxations of saddles are counted apart. The
 * counts are of iterations done (a limit cycle's skipped periods are not
 * counted). Counts
 * are per thread: under OpenMP each thread's own (the examples print them
 * only in a one-thread build). */
#ifndef EX_RELAX_TRACE_H
#define EX_RELAX_TRACE_H
#include <stdio.h>
#include <string.h>

enum { EX_RT_RELAX, EX_RT_NEWTON, EX_RT_FALLBACK, EX_RT_NKIND };
typedef struct ex_relax_counts {
    long long pending[EX_RT_NKIND];           /* runs of the relax_stable call in progress */
    long long it[2][EX_RT_NKIND], calls[2];   /* [0] converged, [1] failed              */
    long long perturb_it, perturb_calls, cut, skip; /* cut: runs a stall test ended early      */
} ex_relax_counts;
static ex_relax_counts ex_rt;
#ifdef _OPENMP
#pragma omp threadprivate(ex_rt)
#endif

static void ex_relax_trace(const char *where, int status, int iterations)
{
    int k, j;
    if (!strcmp(where, "cut")) { ex_rt.cut++; return; }
    if (!strcmp(where, "skip")) { ex_rt.skip += iterations; return; }
    /* a run's count includes the iterations of a limit cycle it skipped */
    if (strcmp(where, "stable") && strcmp(where, "perturb")) { iterations -= (int)ex_rt.skip; ex_rt.skip = 0; }
    if (!strcmp(where, "relax")) ex_rt.pending[EX_RT_RELAX] += iterations;
    else if (!strcmp(where, "newton")) ex_rt.pending[EX_RT_NEWTON] += iterations;
    else if (!strcmp(where, "fallback")) ex_rt.pending[EX_RT_FALLBACK] += iterations;
    else if (!strcmp(where, "stable")) {
        j = status != 0;
        ex_rt.calls[j]++;
        for (k = 0; k < EX_RT_NKIND; ++k) { ex_rt.it[j][k] += ex_rt.pending[k]; ex_rt.pending[k] = 0; }
    } else if (!strcmp(where, "perturb")) {
        ex_rt.perturb_calls++;
        for (k = 0; k < EX_RT_NKIND; ++k) { ex_rt.perturb_it += ex_rt.pending[k]; ex_rt.pending[k] = 0; }
    }
}
/* make links every example against one build/mft_impl.o compiled without
 * the hook (-DMFT_NO_IMPLEMENTATION): the counts need the implementation
 * in the program (cc -O2 -I. examples/reading_table.c -lm) */
#ifdef MFT_NO_IMPLEMENTATION
#define EX_RELAX_TRACE_ON 0
#else
#define EX_RELAX_TRACE_ON 1
#define MFT_RELAX_TRACE(where, status, iterations) ex_relax_trace(where, status, iterations)
#endif

static void ex_relax_trace_print(FILE *f, const char *what)
{
    long long tot = ex_rt.perturb_it, t[2];
    int j;
    (void)ex_relax_trace;
    if (!EX_RELAX_TRACE_ON) {
        fprintf(f, "%s: no iteration counts (the implementation was compiled without MFT_RELAX_TRACE; build the "
                   "example with cc -O2 -I. examples/<name>.c -lm)\n", what);
        return;
    }
    for (j = 0; j < 2; ++j) {
        t[j] = ex_rt.it[j][EX_RT_RELAX] + ex_rt.it[j][EX_RT_NEWTON] + ex_rt.it[j][EX_RT_FALLBACK];
        tot += t[j];
    }
    fprintf(f, "%s: Newton iterations %lld in %lld relaxations (+ %lld perturbed)\n", what, tot,
            ex_rt.calls[0] + ex_rt.calls[1], ex_rt.perturb_calls);
    for (j = 0; j < 2; ++j)
        fprintf(f, "  %-9s %8lld calls %11lld iterations (%5.1f %%): relax %lld, retry Newton %lld, retry fallback %lld\n",
                j ? "failed" : "converged", ex_rt.calls[j], t[j], tot ? 100.0 * (double)t[j] / (double)tot : 0.0,
                ex_rt.it[j][EX_RT_RELAX], ex_rt.it[j][EX_RT_NEWTON], ex_rt.it[j][EX_RT_FALLBACK]);
    fprintf(f, "  perturbed %8lld calls %11lld iterations (%5.1f %%); runs cut by a stall test %lld\n", ex_rt.perturb_calls,
            ex_rt.perturb_it, tot ? 100.0 * (double)ex_rt.perturb_it / (double)tot : 0.0, ex_rt.cut);
}
#endif
