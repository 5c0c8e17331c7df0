/* Mechanical transition graph of the four-module fully bistable MFT (the
 * default case of s11_sweep.c; helical law CHOSEN, NOT FROM THE SI): from
 * each stable state the end force is ramped up and down, and the end
 * displacement up and down, until the fold state changes; the landed
 * configuration is unloaded and matched among the stable states.
 *
 *   cc -std=c99 -O2 -I. examples/s11_transitions.c -o build/s11_transitions -lm
 *   build/s11_transitions [--quiet] [--iterations] [outdir [ramp-mask]]    (default out/, 15)
 *
 * ramp-mask: 1 = force up, 2 = force down, 4 = displacement up, 8 = down.
 * The four ramps run one after another (a progress line on stderr).
 * --iterations: the Newton iterations of the relaxations (sweep, then
 * ramps), converged against failed, on stderr (examples/relax_trace.h).
 * Writes s11_transitions.csv, s11_mech.dot and s11_mech.svg (drawn by the
 * library: Hamming graph in grey, mechanical transitions as arrows). */
#if !defined(_WIN32) && !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L
#endif
#define MFT_IMPLEMENTATION
#include "relax_trace.h" /* --iterations: where the Newton iterations went */
#include "mft.h"
#include "mft_svg.h"

int main(int argc, char **argv)
{
    int quiet = ex_has_flag(argc, argv, "--quiet"), iters = ex_has_flag(argc, argv, "--iterations"), a0 = 1, r, got = 0;
    const char *dir;
    int mask;
    mft_result rc;
    ex_progress prog;
    char path[512], msg[160];
    mft_config cfg = mft_config_default();
    mft_model M;
    static mft_state st[256];
    static mft_transition tr[1024];
    mft_ramp_opts ro;
    int edges[4096], n, ne, nt, i, nav = 0, nlost = 0, nunc = 0, ncount[4] = {0, 0, 0, 0};
    double kh[3] = {1.3, -1.0, 1.3}, bh[2] = {0.2, 1.3}, tref = 0.0;
    double t0;
    FILE *f;
    static const char *rn[4] = {"force up", "force down", "disp up", "disp down"};

    if ((r = ex_check_args(argc, argv,
                           "usage: s11_transitions [--quiet] [--iterations] [outdir [ramp-mask]]   (default out/, 15)\n"
                           "  ramp-mask: 1 = force up, 2 = force down, 4 = displacement up, 8 = down\n",
                           "--quiet --iterations")) >= 0)
        return r;
    for (r = a0 = 1; r < argc; ++r) /* --quiet, --iterations anywhere */
        if (strcmp(argv[r], "--quiet") && strcmp(argv[r], "--iterations")) argv[a0++] = argv[r];
    argc = a0;
    a0 = 1;
    dir = argc > a0 ? argv[a0] : "out";
    mask = argc > a0 + 1 ? atoi(argv[a0 + 1]) : 15;
    if (!ex_mkdir_p(dir)) return 1;
    cfg.n_modules = 4;
    mft_law_trilinear(&cfg.helic_default, kh, bh);
    if (mft_model_init(&M, &cfg, msg, sizeof msg) != MFT_OK) { fprintf(stderr, "%s\n", msg); return 1; }
    if (mft_sweep(&M, NULL, st, 256, &n, NULL, NULL, NULL) != MFT_OK) return 1;
    if (iters) { ex_relax_trace_print(stderr, "S11 sweep"); memset(&ex_rt, 0, sizeof ex_rt); }
    for (i = 0; i < n; ++i) if (fabs(st[i].end.theta) > fabs(tref)) tref = st[i].end.theta;
    if (mft_graph_hamming(st, n, edges, 2048, &ne) != MFT_OK) ne = 0;
    memset(&ro, 0, sizeof ro);
    ro.fmax = 3.0; ro.umax = 8.0; ro.nsteps = 60; ro.nbisect = 6;
    t0 = ex_now();
    nt = 0;
    ex_progress_begin(&prog, "transitions (ramps)", 4, quiet);
    for (r = 0; r < 4; ++r) { /* one ramp kind at a time, for the progress line */
        ex_progress_step(&prog, r);
        if (!(mask & (1 << r))) continue;
        ro.ramps = 1 << r;
        rc = mft_transitions(&M, st, n, &ro, tr + nt, 1024 - nt, &got);
        if (rc != MFT_OK) { fprintf(stderr, "transitions: %s\n", mft_result_string(rc)); return 1; }
        nt += got;
    }
    ex_progress_step(&prog, 4);
    ex_progress_end(&prog);
    if (iters) ex_relax_trace_print(stderr, "transitions (ramps)");
    printf("%d stable states (helical law chosen, not from the SI); %d mechanical transitions in %.1f s\n", n, nt,
           ex_now() - t0);
    snprintf(path, sizeof path, "%s/s11_transitions.csv", dir);
    f = fopen(path, "w");
    if (f) fprintf(f, "from,ramp,switching_load,label_after_snap,nflip,to,hamming1_edge,unconverged_under_load\n");
    for (i = 0; i < nt; ++i) {
        int a = tr[i].from, b = tr[i].to, h1 = 0, e;
        for (e = 0; e < ne && b >= 0; ++e)
            if ((edges[2 * e] == a && edges[2 * e + 1] == b) || (edges[2 * e] == b && edges[2 * e + 1] == a)) h1 = 1;
        ncount[tr[i].ramp]++;
        if (tr[i].nflip > 1) ++nav;
        if (b < 0) ++nlost;
        printf("%-4s %-10s at %7.4f %s -> snap %-4s (%d fold%s) -> unloaded %s%s\n", st[a].label, rn[tr[i].ramp], tr[i].load,
               tr[i].ramp < 2 ? "N " : "mm", tr[i].label, tr[i].nflip, tr[i].nflip > 1 ? "s, avalanche" : "",
               b >= 0 ? st[b].label : "(none)", h1 ? "  [Hamming-1 edge]" : "");
        if (f) fprintf(f, "%s,%s,%.6g,%s,%d,%s,%d,%d\n", st[a].label, rn[tr[i].ramp], tr[i].load, tr[i].label, tr[i].nflip,
                       b >= 0 ? st[b].label : "", h1, tr[i].unconverged);
        if (tr[i].unconverged) ++nunc;
    }
    if (f) fclose(f);
    printf("per ramp: force up %d, force down %d, disp up %d, disp down %d; avalanches %d; unmatched %d; "
           "unconverged under load %d\n", ncount[0], ncount[1], ncount[2], ncount[3], nav, nlost, nunc);
    snprintf(path, sizeof path, "%s/s11_mech.dot", dir);
    mft_graph_write_dot(path, st, n, edges, ne, tr, nt, tref, "S11 four-module MFT: Hamming graph (grey) and mechanical transitions (helical law chosen, not from the SI)");
    snprintf(path, sizeof path, "%s/s11_mech.svg", dir);
    mft_graph_write_svg(path, st, n, edges, ne, tr, nt, tref, "S11 four-module MFT: Hamming graph + mechanical transitions (helical law chosen, not from the SI)");
    printf("wrote %s/s11_transitions.csv, s11_mech.dot, s11_mech.svg\n", dir);
    return 0;
}
