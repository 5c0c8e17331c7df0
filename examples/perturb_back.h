/* examples/perturb_back.h - the brute-force stability check of
 * docs/STUDIES.md §10, one copy for examples/before_after.c and
 * tests/test_tube.c (include after mft.h). Each state is perturbed 5 times
 * (every q_k moved by 1e-3 * draw(rng), draw in [-1, 1]) and relaxed again,
 * 400 iterations at most: relax = 1 the pseudo-transient relaxation, 0 plain
 * Newton. A state came back when all 5 relaxations converged to its fold
 * states with q within 1e-5. The caller brings the generator (draw, rng), so
 * that each keeps its own fixed sequence. */
#ifndef EX_PERTURB_BACK_H
#define EX_PERTURB_BACK_H
#include <math.h>
#include <string.h>

typedef double (*ex_draw_fn)(void *rng);

static inline int ex_came_back(const mft_model *M, const mft_state *s, int relax, ex_draw_fn draw, void *rng)
{
    int t, k, b, nb, back = 1;
    for (t = 0; t < 5; ++t) {
        double x[MFT_STATE_MAX_X], d = 0.0;
        mft_newton_opts o = mft_newton_opts_default();
        mft_solve_info inf;
        int bits[2 * MFT_MAX_MODULES];
        memcpy(x, s->x, sizeof(double) * (size_t)s->nx);
        for (k = 0; k < M->nq; ++k) x[k] += 1e-3 * draw(rng);
        o.relax = relax;
        o.max_iter = 400;
        if (mft_newton(M, NULL, x, &o, &inf, NULL) != MFT_OK) { back = 0; continue; }
        for (k = 0; k < M->nq; ++k) d = fmax(d, fabs(x[k] - s->x[k]));
        nb = mft_fold_states(M, x, bits);
        for (b = 0; b < nb; ++b) if (bits[b] != s->bits[b]) back = 0;
        if (d > 1e-5) back = 0;
    }
    return back;
}

/* how many of the n states s[] came back */
static inline int ex_perturbed_back(const mft_model *M, const mft_state *s, int n, int relax, ex_draw_fn draw, void *rng)
{
    int i, back = 0;
    for (i = 0; i < n; ++i) back += ex_came_back(M, &s[i], relax, draw, rng);
    return back;
}
#endif
