/* mft.h - Mixed Folded Tubes (MFT) with the BiPlan model, in one C header.
 *
 * Version 0.2.0 (2026-12-15). MIT License, full text at the end of the file
 * and in LICENSE. Changes per release: CHANGELOG.md.
 *
 * Simulates origami-inspired mixed folded tubes: rigid elements joined by
 * bistable planar fold strips ("BiPlans"), following the supporting
 * information (SI) S1-S12 of "Beyond Crease Geometry: Multistability in
 * Origami-Inspired Structures through Local Fold Architectures". Every
 * reading of the SI that the text leaves open is listed in docs/MODEL.md.
 *
 * USAGE
 *   In exactly ONE C or C++ file:
 *       #define MFT_IMPLEMENTATION
 *       #include "mft.h"
 *   Everywhere else just #include "mft.h". Link with -lm (and -llapacke
 *   when MFT_USE_LAPACKE is defined). Installed (make install): the flags
 *   come from `pkg-config --cflags --libs mft` (or mft-lapacke), and CMake's
 *   find_package(mft) / add_subdirectory give the target mft::mft.
 *   MFT_NO_IMPLEMENTATION: this file only declares, even where it defines
 *   MFT_IMPLEMENTATION; the implementation is linked from elsewhere. A
 *   program written to build alone (cc prog.c -lm) then also links one
 *   shared copy: cc -DMFT_NO_IMPLEMENTATION prog.c mft_impl.o -lm, with
 *   mft_impl.o compiled once from a file that defines MFT_IMPLEMENTATION
 *   (`make examples` builds every example so).
 *
 * OPTIONS (define before including the implementation)
 *   MFT_STATIC          make every function static (private to one file)
 *   MFT_USE_LAPACKE     enable the LAPACKE linear-solver back ends
 *   MFT_MALLOC/MFT_FREE your allocator: MFT_MALLOC(sz,ctx), MFT_FREE(p,ctx)
 *                       (define both or neither; ctx is the user pointer:
 *                       mft_config.alloc_ctx, copied into the model and
 *                       passed by every allocation made for that model)
 *
 * API CONVENTIONS (the same in every section; README "API conventions")
 *   Returns     A function that can fail returns mft_result: MFT_OK (0) or a
 *               negative MFT_ERR_* code; mft_result_string(code) gives its
 *               text. Counts, indices and flags come back through
 *               out-parameters (mft_sweep *nstates, mft_graph_hamming
 *               *nedges, mft_state_find *index, mft_relax_stable *stable,
 *               mft_kinetic_energy *T). A function declared int is a query
 *               returning a count, index or size >= 0, or -1 for invalid
 *               arguments and nothing else (mft_model_nx, mft_law_segment,
 *               mft_law_phase, mft_law_stable_phases, mft_fold_states,
 *               mft_connector_elongations, mft_fold_bit_*,
 *               mft_state_open_helical); a double is the value, NaN for
 *               invalid arguments; a size_t query is 0 for invalid
 *               arguments. void: the *_free functions only. User callbacks
 *               return int, MFT_OK or a negative code.
 *   Options     Each options struct mft_X_opts has mft_X_opts_default()
 *               and mft_X_opts_resolve(in, out, msg). A zeroed struct and a
 *               NULL pointer both mean the defaults, the same values
 *               mft_X_opts_default() gives (resolve also fills the fields
 *               derived from others, e.g. mft_dyn_opts.h_max); the drivers
 *               resolve through the same private function. A negative,
 *               non-finite or out-of-range field is an error whose message
 *               names the field. mft_config: mft_config_default(), and
 *               mft_model_init resolves it (NULL = defaults).
 *   Workspaces  A driver or evaluator that needs scratch memory takes
 *               `void *work` as its last argument: NULL allocates with
 *               MFT_MALLOC and frees before returning; otherwise a caller
 *               buffer of the matching *_workspace_size(...) bytes, aligned
 *               as malloc's (mft_newton, mft_stability, mft_quasistatic,
 *               mft_dynamic, mft_sweep, mft_newton_deflated, the inertia
 *               functions); with it they allocate nothing up to
 *               MFT_DENSE_WS_MAX_N (64) modules. Result storage: *_size
 *               + *_init into a caller buffer, or *_alloc and *_free
 *               (histories, paths).
 *   Allocators  MFT_MALLOC(sz, ctx) / MFT_FREE(p, ctx): ctx is
 *               mft_config.alloc_ctx, copied into the model and passed at
 *               every allocation made for it; a function without a model
 *               takes alloc_ctx itself (mft_path_alloc,
 *               mft_graph_shortest_path, the data parser).
 *   Errors      One channel: a struct that reports a result carries
 *               msg[MFT_MSG_LEN] (mft_solve_info, mft_history,
 *               mft_dyn_history, mft_sweep_info), a call without one takes
 *               `char *msg` (the *_resolve functions, mft_model_init with
 *               its length); the sentence names the argument, field or
 *               bound ("" on success). Every loop has a bound that ends in
 *               MFT_ERR_LIMIT or MFT_ERR_NOT_CONVERGED; MFT_OK only comes
 *               with finite results; a driver that stops keeps every record
 *               computed before (status and failed step say where).
 *   Names       public mft_*, private mft__*; writers take the output path
 *               first (mft_history_write_csv(path, model, h),
 *               mft_states_write_csv(path, ...)); constants are typedef'd
 *               enums (mft_control, mft_solver, mft_ramp_kind, ...) stored
 *               in int fields.
 *
 * CONTENTS (the model's order, from the fold law up; each section has one
 * ">>name" marker on the declaration side and one on the implementation side,
 * in the same order: grep for ">>name")
 *   1 >>results      error codes and messages
 *   2 >>laws         fold constitutive laws f = Psi'(w)            (S10, Table S1)
 *   3 >>strips       exact BiPlan strip integrals                   (Eqs. 13-16)
 *   4 >>model        structure description, loads, Table S1 defaults (Table S1)
 *   5 >>module       module kinematics, helical BiPlan, g_C, g_F    (S5.A, S6)
 *   6 >>connector    SPC / TPC circular-crease connectors           (S5.B)
 *   7 >>contact      smoothed Fischer-Burmeister contact            (S2, S7)
 *   8 >>chain        global reconstruction, end outputs             (S8)
 *   9 >>assembly     augmented residual and Jacobian
 *  10 >>linalg       dense LU, Cholesky, symmetric eigenvalues, LAPACKE
 *  11 >>newton       Newton / Gauss-Newton with pseudo-transient fallback,
 *                    the structured chain solve                     (S4)
 *  12 >>stability    constrained reduced-Hessian criterion          (S9, S11)
 *  13 >>quasistatic  incremental quasi-static driver and history    (S4, Fig. S2.B)
 *  14 >>continuation pseudo-arclength path following, special points (S4, S9)
 *  15 >>dynamic      inertia, implicit Newton time integration      (S3, S4)
 *  16 >>studies      state sweeps, graphs, distributions, maps      (S9, S11, S12)
 *  17 >>calibration  measured data, model-based fit, effect loop    (S10)
 *                    (MFT_NO_CALIBRATION leaves the whole section out)
 *
 * UNITS: mm, N, s. Angles are radians in the API; *_deg fields are degrees.
 *
 * THREAD SAFETY
 *   The library has no mutable global or static state: every function works
 *   only on the objects passed to it. Calls on different objects may run in
 *   parallel threads (one model may be shared read-only by many solves; a
 *   history, workspace or options struct belongs to one call at a time).
 *   tests/thread_check.c runs ramps and a sweep in four threads on one
 *   shared model under ThreadSanitizer (part of make test).
 *
 * ERROR HANDLING
 *   Failures are reported, never fatal: nothing prints, exits or aborts
 *   (see API CONVENTIONS above for codes and messages).
 */
#ifndef MFT_H_INCLUDED
#define MFT_H_INCLUDED

#include <stddef.h>

#define MFT_VERSION_MAJOR 0
#define MFT_VERSION_MINOR 2
#define MFT_VERSION_PATCH 0
#define MFT_VERSION_STRING "0.2.0"

#ifdef MFT_STATIC
#define MFTDEF static
#else
#define MFTDEF extern
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* ======================================================================
 * 1 >>results : error codes. MFT_OK = 0, failures are negative.
 * ==================================================================== */
#define MFT__RESULT_LIST(X) \
    X(MFT_OK,                  0, "success") \
    X(MFT_ERR_ARG,            -1, "invalid argument (NULL pointer or size out of range)") \
    X(MFT_ERR_GEOMETRY,       -2, "invalid geometry: need R>0, l>0, 0<beta<90 deg and 0 < H2 = l*tan(beta) < H (raise H or lower beta)") \
    X(MFT_ERR_NONFINITE,      -3, "a non-finite number (NaN or Inf) was given or produced") \
    X(MFT_ERR_LAW,            -4, "invalid fold law: need 1..8 segments, breakpoints > 0 and strictly increasing, finite slopes") \
    X(MFT_ERR_LAW_UNSTABLE,   -5, "fold law has no stable open phase where one is required (last slope must be > 0 with a zero of f beyond the spinodal)") \
    X(MFT_ERR_NOMEM,          -6, "out of memory (or the workspace given is too small: query its size first)") \
    X(MFT_ERR_SINGULAR,       -7, "singular linear system (the structure has an unconstrained mode)") \
    X(MFT_ERR_NOT_CONVERGED,  -8, "Newton did not converge (raise max_iter, use more load steps, or loosen tol_res)") \
    X(MFT_ERR_PARSE,          -9, "malformed input data") \
    X(MFT_ERR_UNSUPPORTED,   -10, "not available in this build (define MFT_USE_LAPACKE and link -llapacke)") \
    X(MFT_ERR_CAPACITY,      -11, "capacity exceeded (too many modules, segments or records)") \
    X(MFT_ERR_LIMIT,         -12, "a work bound was reached (iterations, steps or substeps; the message names the bound to raise)") \
    X(MFT_ERR_CONTROL,       -13, "load control mismatch (the history or state vector was sized for the other MFT_CONTROL_*)") \
    X(MFT_ERR_IO,            -14, "a file could not be opened, read or written") \
    X(MFT_ERR_INADMISSIBLE,  -15, "a converged step is not admissible (an element rotation beyond a quarter turn, a jump beyond the per-step bound, or a non-finite energy; docs/MODEL.md §8b): the history ends before it") \
    X(MFT_ERR_NOT_FOUND,     -16, "no such item (a state label not in the list)")

typedef enum mft_result {
#define MFT__X(name, val, msg) name = val,
    MFT__RESULT_LIST(MFT__X)
#undef MFT__X
    MFT_RESULT_MIN_ = -17
} mft_result;

/* Error text: the structs that report a result (mft_solve_info, mft_history,
 * mft_dyn_history, mft_sweep_info) carry msg[MFT_MSG_LEN], a sentence naming
 * the offending argument, option field or bound ("" on success). */
#define MFT_MSG_LEN 128

/* Text for a result code (never NULL). */
MFTDEF const char *mft_result_string(int code);
/* Runtime version string, equal to MFT_VERSION_STRING. */
MFTDEF const char *mft_version(void);

/* ======================================================================
 * 2 >>laws : fold constitutive laws. Force per unit fold length f(w) [N/mm]
 * of the local elongation (opening) w [mm], f(0) = 0, piecewise linear:
 *   slope k[0] on w < brk[0], k[j] on brk[j-1] <= w < brk[j], k[nseg-1]
 *   beyond the last breakpoint; f continuous. Psi(w) = int_0^w f.
 * For w < 0 (reachable only inside the contact smoothing) slope k[0]
 * continues. Table S1: circular folds k = [0.9,-0.2,0.6] N/mm^2,
 * breakpoints [0.2,1.3] mm; helical fold linear, k = 1.3 N/mm^2.
 * ==================================================================== */
#define MFT_LAW_MAX_SEG 8

typedef struct mft_law {
    int    nseg;                    /* number of linear segments, 1..8     */
    double k[MFT_LAW_MAX_SEG];      /* slopes [N/mm^2], (nseg)             */
    double brk[MFT_LAW_MAX_SEG];    /* breakpoints [mm], (nseg-1), > 0, increasing */
    /* derived by mft_law_init: */
    double fb[MFT_LAW_MAX_SEG];     /* f at each breakpoint [N/mm]         */
    double pb[MFT_LAW_MAX_SEG];     /* Psi at each breakpoint [N]          */
} mft_law;

/* Set up a general piecewise-linear law; copies k (nseg) and brk (nseg-1). */
MFTDEF mft_result mft_law_init(mft_law *law, int nseg, const double *k, const double *brk);
MFTDEF mft_result mft_law_linear(mft_law *law, double k);
MFTDEF mft_result mft_law_trilinear(mft_law *law, const double k[3], const double brk[2]);
/* Table S1 laws. */
MFTDEF mft_result mft_law_table_s1_circ(mft_law *law);
MFTDEF mft_result mft_law_table_s1_helic(mft_law *law);
/* Index of the segment holding w (0..nseg-1). */
MFTDEF int    mft_law_segment(const mft_law *law, double w);
MFTDEF double mft_law_force(const mft_law *law, double w);     /* f(w)     */
MFTDEF double mft_law_energy(const mft_law *law, double w);    /* Psi(w)   */
MFTDEF double mft_law_stiffness(const mft_law *law, double w); /* f'(w)    */
/* Stable phases: the w >= 0 where f = 0 and f' > 0 (w = 0 always counts when
 * k[0] > 0). Writes up to max values into w_out, returns how many exist. */
MFTDEF int mft_law_stable_phases(const mft_law *law, double *w_out, int max);
/* MFT_OK if the law has an open stable phase w* > 0 (bistable), else
 * MFT_ERR_LAW_UNSTABLE. */
MFTDEF mft_result mft_law_check_bistable(const mft_law *law);
/* Phase of w: 0 = closed side (below the first negative-slope segment),
 * 2 = open side (beyond the last negative-slope segment), 1 = spinodal.
 * A law without a negative slope is all closed (0). */
MFTDEF int mft_law_phase(const mft_law *law, double w);

/* ======================================================================
 * 3 >>strips : a BiPlan strip of length L whose elongation varies linearly
 * from wa (x = 0) to wb (x = L). Exact (piecewise Simpson) integrals:
 *   E   = int_0^L Psi(w(x)) dx
 *   g   = [dE/dwa, dE/dwb]
 *   h   = [d2E/dwa2, d2E/dwa dwb, d2E/dwb2]
 * Any of g, h may be NULL. Robust for wa == wb and for any breakpoints.
 * ==================================================================== */
MFTDEF double mft_strip_energy(const mft_law *law, double L, double wa, double wb,
                               double g[2], double h[3]);
/* Length fractions of the strip in phase 0 (closed), 1 (spinodal), 2 (open). */
MFTDEF mft_result mft_strip_phase_fractions(const mft_law *law, double wa, double wb, double frac[3]);

/* ======================================================================
 * 4 >>model : the structure description (immutable during a solve).
 *
 * Modules m = 0..N-1 (0 sits on the clamped base, N-1 carries the free
 * end). Interface j = 0..N-2 joins module j (upstream, SI "k") to module
 * j+1 (downstream, SI "m"/"n"); it carries gamma_j and a circular fold.
 * Generalised coordinates q (nq = 4N-1), SI Eq. 21:
 *   q[3m+0] = u_m, q[3m+1] = phi1_m, q[3m+2] = phi2_m,  q[3N+j] = gamma_j.
 * Unknown vector x (n = nq + 2N + 3N-1 [+1]):
 *   x[0..nq)             q
 *   x[nq+2m+0, +1]       multipliers of g_C, g_F of module m    (S6)
 *   x[nq+2N+2m+0, +1]    contact multipliers at w0, wa of module m (S7)
 *   x[nq+4N+j]           contact multiplier of connector j      (Eq. 20)
 *   x[n-1]               end-displacement multiplier (only under
 *                        MFT_CONTROL_DISP; reaction force = -x[n-1])
 * ==================================================================== */
/* Largest N of the fixed-size arrays in mft_config / mft_model (override with
 * -DMFT_MAX_MODULES=...; the solvers themselves size everything from the
 * model: a ramp of a few thousand modules needs only this raised). */
#ifndef MFT_MAX_MODULES
#define MFT_MAX_MODULES 128
#endif
#define MFT_NODES 7 /* A B C D E F G, SI S5.A */

typedef enum mft_connector_kind { MFT_CON_DEFAULT = 0, MFT_CON_SPC = 1, MFT_CON_TPC = 2 } mft_connector_kind;
/* Handedness of a module (docs/MODEL.md §4):
 *  MIRRORED   : mirror image about its axis line s = 0 (s -> -s);
 *  MIRRORED_Z : mirror image about the plane z = l/2 across the tube axis: the
 *               helix handedness flips AND the faces swap ends, so its upstream
 *               face is element 1's full face B-C (an SPC faces it) and its
 *               downstream face is split H1 | H2 (a TPC faces it). */
typedef enum mft_hand {
    MFT_HAND_DEFAULT = 0, MFT_HAND_STANDARD = 1, MFT_HAND_MIRRORED = 2, MFT_HAND_MIRRORED_Z = 3
} mft_hand;
typedef enum mft_contact_de {
    MFT_CONTACT_DE_DEFAULT = 0, MFT_CONTACT_DE_OFF = 1, MFT_CONTACT_DE_ON = 2
} mft_contact_de;
/* Module kinematics readings (docs/MODEL.md, reading study):
 *  LITERAL    : S5.A-S6 as written: pivots A, G, one shared u, g_C = g_F = 0 on
 *               every module -> one internal dof, the helical BiPlan is a wedge
 *               hinged at D/E.
 *  FREE_ENDS  : S6 read as boundary conditions of the test of Fig. 2.C, not of
 *               every module: g_C, g_F are not imposed, the axial translation u
 *               (then a zero-energy gauge mode) is pinned to 0 by the g_C
 *               multiplier; phi1, phi2 set w0 and wa independently. */
typedef enum mft_kinematics {
    MFT_KIN_DEFAULT = 0, MFT_KIN_LITERAL = 1, MFT_KIN_FREE_ENDS = 2, MFT_KIN_COUNT_ = 3
} mft_kinematics;
/* Global reconstruction (docs/MODEL.md §5):
 *  CLAMPED : (default) the base face of module 0 does not move; no module's own
 *            translation u enters the reconstruction; interface j places the
 *            downstream module at gap gamma_j from the upstream module's
 *            downstream face, rotated with that face for an SPC:
 *            T_j = Tr(p) R(theta) Tr([l + gamma - p_z, 0]) (SPC), Tr([l + gamma, 0])
 *            (TPC); the reconstructed SPC gap is then Eq. 15's gap.
 *  LITERAL : Eqs. 22-24 as written (u_0 translates the whole tube; the
 *            reconstructed SPC gap is gamma - u_k). */
typedef enum mft_chain {
    MFT_CHAIN_DEFAULT = 0, MFT_CHAIN_CLAMPED = 1, MFT_CHAIN_LITERAL = 2, MFT_CHAIN_COUNT_ = 3
} mft_chain;
/* Connector gaps (docs/MODEL.md §4):
 *  EQ15  : Eq. 15 as written, whatever faces meet. Behind a module
 *          whose downstream face is whole (a standard one) a TPC's pair 2
 *          starts at gamma while the geometry puts it at gamma + H tan phi1^(k):
 *          the reconstruction then overlaps (2.1-2.4 mm in the S11 sweeps).
 *  FACES : (default; a documented deviation from Eq. 15 as written) each
 *          pair's end elongations are the axial gaps, at equal height in
 *          the connector's frame, between the faces that actually
 *          meet: a standard module's downstream face is element 1's whole face
 *          B-C, its upstream face is split into A-D (0..H1) and E-G (H1..H); a
 *          module mirrored in z has them the other way round. A split face
 *          gives two pairs (0..H1 from the A end, H..H1 from the G end), two
 *          whole faces one pair over 0..H. This is Eq. 15 where the faces are
 *          the ones its formula assumes (SPC: whole | whole; TPC: split | split,
 *          pair 1 with the SPC's sign), and the reconstruction's gaps in every
 *          case: the reconstruction is the structure the energy sees (no overlap).
 *          Interfaces touching a module mirrored in s keep EQ15. */
typedef enum mft_connector_form {
    MFT_CONFORM_DEFAULT = 0, MFT_CONFORM_FACES = 1, MFT_CONFORM_EQ15 = 2, MFT_CONFORM_COUNT_ = 3
} mft_connector_form;
typedef enum mft_node {
    MFT_NODE_A, MFT_NODE_B, MFT_NODE_C, MFT_NODE_D, MFT_NODE_E, MFT_NODE_F, MFT_NODE_G
} mft_node;

/* Zero-initialised = Table S1 semi-bistable MFT with the documented choices. */
typedef struct mft_config {
    int    n_modules;      /* N; default 6 (Table S1), 1..MFT_MAX_MODULES           */
    double R;              /* tube radius [mm]; default 2.0                          */
    double l;              /* module length [mm]; default 3.6                        */
    double beta_deg;       /* helical fold inclination [deg]; default 60             */
    double H;              /* development height [mm]; 0 => H_factor*pi*R. It is
                              the circumference of the tube the model describes: the
                              length of every circular fold (mft_model_fold_length),
                              and the end loads act on that whole tube
                              (docs/MODEL.md §7)                                     */
    double H_factor;       /* H = H_factor*pi*R when H == 0; default 2 (the full
                              development of the tube of radius R)                   */
    double eps;            /* smoothed Fischer-Burmeister epsilon; default 1e-4      */
    double end_s;          /* s of the end point on face B-C of module N-1 as a
                              fraction of H; default 0.5 (mid-face)                   */
    int    contact_de;     /* contact at the D/E end of the helical BiPlans (S7):
                              MFT_CONTACT_DE_DEFAULT = off (w0 >= 0 holds by the
                              kinematics, docs/MODEL.md), MFT_CONTACT_DE_ON = the
                              literal SI (needs eps >= ~1e-4 to converge); the
                              default is ON under MFT_KIN_FREE_ENDS (regular there)  */
    int    kinematics;     /* MFT_KIN_*; default MFT_KIN_LITERAL                     */
    int    chain;          /* MFT_CHAIN_*; default MFT_CHAIN_CLAMPED                 */
    int    connector_form; /* MFT_CONFORM_*; default MFT_CONFORM_FACES (the gaps of
                              the faces that meet, so the reconstruction is the
                              structure the energy sees); MFT_CONFORM_EQ15 = Eq. 15
                              as written (docs/MODEL.md §4)                          */
    int    connector[MFT_MAX_MODULES]; /* (N-1) type of interface j; default
                              alternating SPC, TPC, SPC, ... (choice)               */
    int    hand[MFT_MAX_MODULES];      /* (N) handedness of module m; default standard */
    mft_law helic[MFT_MAX_MODULES];    /* (N) helical fold law of module m; nseg == 0
                              => helic_default                                      */
    mft_law circ[MFT_MAX_MODULES];     /* (N-1) circular fold law of interface j;
                              nseg == 0 => circ_default                             */
    mft_law helic_default; /* nseg == 0 => Table S1 linear 1.3 N/mm^2              */
    mft_law circ_default;  /* nseg == 0 => Table S1 trilinear                      */
    void   *alloc_ctx;     /* user pointer handed to MFT_MALLOC/MFT_FREE by every
                              allocation made for this model (copied to
                              mft_model.alloc_ctx); NULL by default              */
} mft_config;

typedef struct mft_model {
    int    N, nq, nmu, nlam;  /* sizes; n = nq+nmu+nlam (+1 under MFT_CONTROL_DISP) */
    double R, l, beta, H, H1, H2, a, eps, end_s;
    double cb, sb;            /* cos(beta), sin(beta)                               */
    int    con[MFT_MAX_MODULES];   /* (N-1) MFT_CON_SPC / MFT_CON_TPC              */
    int    sig[MFT_MAX_MODULES];   /* (N) own-frame angle = sig * phi (+1 / -1)      */
    int    mir[MFT_MAX_MODULES];   /* (N) 0 standard, 1 mirrored in s, 2 mirrored in z */
    int    contact_de;             /* 1: D/E contact enforced, 0: its multiplier is 0 */
    int    kin;                    /* MFT_KIN_LITERAL or MFT_KIN_FREE_ENDS           */
    int    chain;                  /* MFT_CHAIN_CLAMPED or MFT_CHAIN_LITERAL         */
    int    conform;                /* MFT_CONFORM_FACES or MFT_CONFORM_EQ15          */
    mft_law helic[MFT_MAX_MODULES];
    mft_law circ[MFT_MAX_MODULES];
    double node0[MFT_NODES][2];    /* reference nodes of a standard module          */
    double end0[2];                /* reference (q = 0) global end point            */
    void  *alloc_ctx;              /* from mft_config.alloc_ctx                      */
} mft_model;

MFTDEF mft_config mft_config_default(void);
/* Validate cfg and fill model. Returns MFT_OK or a negative code; msg (may be
 * NULL) receives a sentence naming the offending field (msg_len bytes). */
MFTDEF mft_result mft_model_init(mft_model *model, const mft_config *cfg, char *msg, size_t msg_len);
/* Size of the unknown vector x for the given control (MFT_CONTROL_*). */
MFTDEF int mft_model_nx(const mft_model *model, int control);
/* Length of one circular fold [mm] = model->H, the circumference of the tube
 * the development describes (docs/MODEL.md §7): a circular fold law f [N/mm]
 * gives the uniform connector force f * mft_model_fold_length(model), the
 * same as a Circular Folded Tube of that circumference. The one place the
 * calibration reads the fold length of an MFT from. */
MFTDEF double mft_model_fold_length(const mft_model *model);

/* ======================================================================
 * Loads (global frame, virtual work, S8 last paragraph).
 * ==================================================================== */
typedef enum mft_control { MFT_CONTROL_FORCE = 0, MFT_CONTROL_DISP = 1 } mft_control;
typedef struct mft_load {
    int    control;   /* MFT_CONTROL_FORCE (default) or MFT_CONTROL_DISP         */
    double Fz, Fs;    /* end force [N]: axial (tension +) and transverse (s)     */
    double M;         /* end moment [N mm], work-conjugate to the end slope       */
    double uz;        /* prescribed axial end displacement [mm] (DISP only)       */
} mft_load;

/* End outputs (S9, S12): displacement of the end point and end slope. */
typedef struct mft_end {
    double uz, us;    /* axial and transverse (radial) end displacement [mm]     */
    double theta;     /* end slope: global rotation of module N-1's element 1    */
    double reaction;  /* axial end force [N] (the multiplier under DISP)          */
} mft_end;

typedef struct mft_energies {
    double helical, connector, contact, external, total; /* [N mm]; contact = -sum lambda w,
                       external = -W_ext; total = helical + connector + external  */
} mft_energies;

/* ======================================================================
 * 5 >>module : module kinematics evaluated on q (no multipliers needed).
 * The evaluators of sections 5-9 return MFT_ERR_ARG for a NULL pointer, an
 * uninitialised model or an index out of range (and write NaN into the
 * outputs they were given), else MFT_OK.
 * ==================================================================== */
/* Boundary elongations [w0, wa] of module m's helical BiPlan (Eq. 12, with the
 * sign that makes opening positive, docs/MODEL.md). */
MFTDEF mft_result mft_module_elongations(const mft_model *model, const double *q, int m, double w[2]);
/* Constraint measures [g_C, g_F] of module m (Eq. 18). */
MFTDEF mft_result mft_module_constraints(const mft_model *model, const double *q, int m, double g[2]);

/* ======================================================================
 * 6 >>connector : SPC / TPC connectors evaluated on q.
 * ==================================================================== */
/* End elongations of connector j's pairs. Eq. 15 (MFT_CONFORM_EQ15):
 * SPC -> 1 pair, TPC -> 2 pairs. Face gaps (MFT_CONFORM_FACES, default): 1 pair over
 * [0, H] where two whole faces meet, else 2 pairs (pair 1 over [0, H1] from
 * the A end, pair 2 over [H, H1] from the G end). w[2*p+0] at x=0,
 * w[2*p+1] at x=H_p. Returns the number of pairs. */
MFTDEF int mft_connector_elongations(const mft_model *model, const double *q, int j, double w[4]);

/* ======================================================================
 * 7 >>contact : the contact terms (S2, S7) have no public entry of their
 * own; mft_residual assembles them, mft_energies_eval reports their energy.
 * ==================================================================== */

/* ======================================================================
 * 8 >>chain : global reconstruction and end outputs (S8).
 * ==================================================================== */
/* Global node positions (Eq. 28): X[(m*7 + node)*2 + {0,1}], (N*7*2). Under
 * the default MFT_CHAIN_CLAMPED the base face of module 0 is fixed and each
 * interface places its downstream module at the gap Eq. 15 uses; under
 * MFT_CHAIN_LITERAL Eqs. 22-24 as written (docs/MODEL.md §5). */
MFTDEF mft_result mft_global_nodes(const mft_model *model, const double *q, double *X);
/* End point global position P[2] and end outputs (reaction left 0). */
MFTDEF mft_result mft_end_outputs(const mft_model *model, const double *q, mft_end *out);

/* ======================================================================
 * 9 >>assembly : the augmented system.
 * ==================================================================== */
/* Energies at x (contact uses the multipliers in x). */
MFTDEF mft_result mft_energies_eval(const mft_model *model, const mft_load *load, const double *x,
                                    mft_energies *e);
/* Residual r (nx) and, if J != NULL, its Jacobian J (nx*nx, row-major,
 * J[i*nx+k] = dr_i/dx_k). Returns MFT_OK or MFT_ERR_NONFINITE. */
MFTDEF mft_result mft_residual(const mft_model *model, const mft_load *load, const double *x, double *r,
                               double *J);
/* Potential Pi(q) - W_ext(q), its gradient g (nq) and Hessian Hs (nq*nq),
 * both optional (no constraints, no contact). */
MFTDEF double mft_potential(const mft_model *model, const mft_load *load, const double *q,
                            double *g, double *Hs);

/* ======================================================================
 * 10 >>linalg : dense kernels.
 * ==================================================================== */
/* Dense kernels (row-major). Return MFT_OK or MFT_ERR_SINGULAR. */
MFTDEF mft_result mft_lu_solve(int n, double *A, double *b, int *piv);
MFTDEF mft_result mft_cholesky_solve(int n, double *A, double *b);
/* Symmetric eigenvalues (Householder tridiagonalisation + implicit QL): A (n*n,
 * destroyed; its symmetric part is used), eig (n, ascending),
 * V (n*n, columns = eigenvectors) may be NULL. MFT_ERR_ARG for n out of
 * 1..46340 or a NULL A or eig; MFT_ERR_NOT_CONVERGED if QL needs over 60 sweeps
 * on one eigenvalue. */
MFTDEF mft_result mft_sym_eig(int n, double *A, double *eig, double *V);

/* ======================================================================
 * 11 >>newton : Newton solvers and the Jacobian solve.
 * ==================================================================== */
typedef enum mft_solver {
    MFT_SOLVER_LU = 0,          /* built-in Newton, partial-pivot LU (default)  */
    MFT_SOLVER_GN_CHOLESKY = 1, /* built-in Gauss-Newton, normal equations + Cholesky */
    MFT_SOLVER_LAPACK_LU = 2,   /* LAPACKE_dgesv (MFT_USE_LAPACKE)              */
    MFT_SOLVER_LAPACK_CHOL = 3, /* LAPACKE_dposv on the normal equations        */
    MFT_SOLVER_STRUCTURED = 4,  /* built-in structured (block-tridiagonal band) LU, O(N) */
    MFT_SOLVER_DENSE_LU = 5     /* built-in dense partial-pivot LU at every N   */
} mft_solver;
/* MFT_SOLVER_LU picks the structured LU from MFT_STRUCTURED_MIN_N modules up
 * and the dense LU below (same answers to rounding, docs/MODEL.md
 * "structured solve"). */
typedef struct mft_newton_opts {
    int    solver;      /* MFT_SOLVER_*; default MFT_SOLVER_LU                    */
    int    max_iter;    /* default 60                                             */
    double tol_res;     /* max-norm of the residual; default 1e-9                 */
    double tol_step;    /* max-norm of the coordinate step dq relative to 1+|q|;
                           default 1e-9 (multipliers excluded: docs/MODEL.md)     */
    int    relax;       /* 1: pseudo-transient continuation from the start (finds
                           a nearby stable state); 0: Newton + line search, falling
                           back to relaxation when it stalls (default)            */
    int    no_fallback; /* 1: never fall back to relaxation                        */
    double lm;          /* Levenberg-Marquardt damping of GN (scaled); default 1e-12 */
} mft_newton_opts;
typedef struct mft_solve_info {
    int    status;      /* MFT_OK or negative                                     */
    int    iterations;
    int    relaxed;     /* 1 if pseudo-transient relaxation was used              */
    double res_norm, step_norm;
    char   msg[MFT_MSG_LEN]; /* on failure: what failed, naming the field/bound */
} mft_solve_info;
/* Defaults (a zeroed struct resolves to the same values): solver LU,
 * max_iter 60, tol_res 1e-9, tol_step 1e-9, relax 0, no_fallback 0, lm 1e-12. */
MFTDEF mft_newton_opts mft_newton_opts_default(void);
/* The values a solver will use for in (NULL = defaults): zero fields take the
 * defaults; a negative, non-finite or out-of-range field gives MFT_ERR_ARG and
 * msg (MFT_MSG_LEN bytes, may be NULL) names it. */
#define MFT_NEWTON_MAX_ITER 100000000
MFTDEF mft_result mft_newton_opts_resolve(const mft_newton_opts *in, mft_newton_opts *out, char *msg);
/* Bytes of workspace mft_newton needs for any model of at most nx unknowns:
 * every solver up to MFT_DENSE_WS_MAX_N (64) modules, the structured path
 * above (a dense solve there allocates its own workspace). */
MFTDEF size_t mft_newton_workspace_size(int nx);
/* Bytes for one solver choice (MFT_SOLVER_*) only. */
MFTDEF size_t mft_newton_workspace_size_solver(int nx, int solver);
/* Solve r(x) = 0 in place. work: mft_newton_workspace_size(nx) bytes, or NULL
 * to allocate with MFT_MALLOC (ctx = model->alloc_ctx). Returns info->status;
 * info->msg names the failing option field or bound. */
MFTDEF mft_result mft_newton(const mft_model *model, const mft_load *load, double *x,
                             const mft_newton_opts *opts, mft_solve_info *info, void *work);
/* Solve J(x) dx = rhs with the Jacobian of mft_residual at x through the
 * given back end (MFT_SOLVER_*; LU = automatic choice, the normal-equation
 * solvers return the least-squares step). Returns MFT_OK, MFT_ERR_SINGULAR,
 * MFT_ERR_ARG, MFT_ERR_NOMEM or MFT_ERR_UNSUPPORTED. */
MFTDEF mft_result mft_jacobian_solve(const mft_model *model, const mft_load *load, const double *x, int solver,
                                     const double *rhs, double *dx);
/* Bordered system [J c; d^T e] [dx; ds] = [rhs; g] (an arc-length step), by
 * block elimination over one factorization of J (so J itself must be
 * regular; c = d = NULL is mft_jacobian_solve). */
MFTDEF mft_result mft_jacobian_solve_bordered(const mft_model *model, const mft_load *load, const double *x, int solver,
                                              const double *rhs, const double *c, const double *d, double e, double g,
                                              double *dx, double *ds);

/* ======================================================================
 * 12 >>stability : constrained reduced Hessian (Hessian of the Lagrangian on
 * the null space of the active constraint and contact Jacobian).
 * ==================================================================== */
typedef struct mft_stability_info {
    int    stable;        /* 1 iff the reduced Hessian is positive definite       */
    int    ndof;          /* dimension of the null space                          */
    int    nactive;       /* active contacts                                      */
    double min_eig;       /* smallest reduced eigenvalue (scaled coordinates)     */
    double eig[4 * MFT_MAX_MODULES]; /* (ndof) ascending                          */
} mft_stability_info;
/* work: NULL to allocate, or mft_stability_workspace_size(nx) bytes.
 * dir (nq, may be NULL) receives the eigenvector of the smallest eigenvalue. */
MFTDEF size_t mft_stability_workspace_size(int nx);
MFTDEF mft_result mft_stability(const mft_model *model, const mft_load *load, const double *x,
                                mft_stability_info *info, double *dir, void *work);
/* Fold states (0 closed / 1 open by the stable phase over the greater fraction
 * of the fold's length, S11). bits[] has 2N-1 entries in S11 order: from the
 * free end to the base: helical N-1, circular N-2, helical N-2, ..., circular 0,
 * helical 0. Returns the number of folds. */
MFTDEF int mft_fold_states(const mft_model *model, const double *q, int *bits);
/* Initial guess x (nx for MFT_CONTROL_FORCE) toward prescribed fold branches
 * (S11): bits in the mft_fold_states order, 1 = start the fold in its law's
 * open stable phase (scaled by `open_scale`, default 1 when <= 0: use > 1 to
 * start a wedge past its open threshold). LITERAL kinematics: the helical fold
 * is placed on the exact constraint manifold (parametrised by phi1; u and phi2
 * solved from g_C = g_F = 0) with w_a = open_scale * w*; FREE_ENDS: phi1, phi2
 * give w0 = wa = open_scale * w* to first order. Connectors: gamma = w*.
 * A fold whose law has no open phase is left closed. Returns MFT_OK. */
MFTDEF mft_result mft_state_guess(const mft_model *model, const int *bits, double open_scale, double *x);
/* Label of a bit string (S11/Fig. S4): hex of the bits with leading zeros
 * padded to whole hex digits. buf >= (nbits+3)/4+1 bytes, 0 <= nbits <= 64.
 * Returns MFT_OK or MFT_ERR_ARG (NULL, nbits out of range; buf untouched). */
MFTDEF mft_result mft_state_label(const int *bits, int nbits, char *buf);

/* ======================================================================
 * 13 >>quasistatic : incremental driver (S4, Fig. S2.B).
 * ==================================================================== */
typedef struct mft_record {
    double       t;          /* load parameter in [0, 1]                      */
    mft_load     load;       /* the load of this step                         */
    mft_energies e;
    mft_end      end;
    int          iterations, relaxed, stable;  /* stable: -1 if not tested    */
    int          substeps;   /* Newton solves that reached this record (1 = the
                                step was not cut)                              */
    double      *x;          /* (nx) solution                                  */
    double      *nodes;      /* (N*7*2) global nodes                           */
} mft_record;

typedef struct mft_history {
    int         count, cap, nx, N;
    int         status;      /* MFT_OK, or the code of the step that failed    */
    int         failed_step; /* -1 or the step index that did not converge     */
    mft_record *rec;         /* (cap)                                          */
    void       *owned;       /* memory owned by the history (mft_history_free) */
    void       *alloc_ctx;   /* allocator user pointer of owned (model's)      */
    char        msg[MFT_MSG_LEN]; /* why the run stopped ("" on success)       */
} mft_history;

typedef struct mft_qs_opts {
    int             nsteps;     /* load steps after the reference state; default 40 */
    mft_load        load_start; /* load at t = 0 (default zero)                    */
    mft_load        load_end;   /* load at t = 1                                   */
    mft_newton_opts newton;
    int             stability;  /* 1: classify each step (default 0)               */
    int             max_cuts;   /* a failed step is halved up to max_cuts times
                                   (floor: the step / 2^max_cuts); each converged
                                   part doubles the step again, up to the nominal
                                   one; at the floor under force control (a snap
                                   past a limit point), unless newton.no_fallback,
                                   one pseudo-transient
                                   relaxation at the step's end load with 200 x
                                   newton.max_iter iterations before the sweep
                                   stops (docs/MODEL.md §16); default 10          */
    int             no_cut;     /* 1: stop at the first failed step (no cutting)   */
    void (*progress)(void *user, int step, int nsteps); /* may be NULL            */
    void           *user;
} mft_qs_opts;

/* History storage: bytes for cap records, init into a caller buffer, or
 * allocate (pair with mft_history_free). */
MFTDEF size_t mft_history_size(const mft_model *model, int control, int cap);
MFTDEF mft_result mft_history_init(mft_history *h, const mft_model *model, int control, int cap,
                                   void *buf, size_t bytes);
MFTDEF mft_result mft_history_alloc(mft_history *h, const mft_model *model, int control, int cap);
MFTDEF void   mft_history_free(mft_history *h);
/* Reference relaxation (clamped base only) into x (nx for load->control). */
MFTDEF mft_result mft_reference(const mft_model *model, int control, double *x, mft_solve_info *info);
/* Run the sweep (opts NULL = defaults); the history holds record 0 (the
 * equilibrium at load_start: the reference, carried to load_start first when
 * that load is not zero) and one record per converged step. A step whose
 * Newton solve fails is cut (see max_cuts); when it still fails at the floor
 * the sweep stops, hist->status and hist->failed_step say why, and every
 * converged record is kept. work: NULL (allocate with MFT_MALLOC, ctx =
 * model->alloc_ctx) or mft_quasistatic_workspace_size(model,
 * opts->load_end.control) bytes aligned as malloc's: with it the ramp
 * (reference, steps, stability) allocates nothing up to MFT_DENSE_WS_MAX_N
 * (64) modules. */
MFTDEF size_t mft_quasistatic_workspace_size(const mft_model *model, int control);
MFTDEF mft_result mft_quasistatic(const mft_model *model, const mft_qs_opts *opts, mft_history *hist, void *work);
/* Defaults (a zeroed struct or NULL resolves to the same): nsteps 40, zero
 * loads, Newton as mft_newton_opts_default(), stability 0. resolve: the values
 * mft_quasistatic uses, or MFT_ERR_ARG/_CONTROL/_NONFINITE naming the field. */
#define MFT_QS_MAX_STEPS 10000000
MFTDEF mft_qs_opts mft_qs_opts_default(void);
MFTDEF mft_result mft_qs_opts_resolve(const mft_qs_opts *in, mft_qs_opts *out, char *msg);
/* Write a history as CSV (one row per record; the coordinates as u<m>,
 * phi1_<m>, phi2_<m>, gamma<j>). MFT_OK, MFT_ERR_ARG, or MFT_ERR_IO when the
 * file cannot be opened or written. */
MFTDEF mft_result mft_history_write_csv(const char *path, const mft_model *model, const mft_history *h);

/* ======================================================================
 * 14 >>continuation : pseudo-arclength path following (docs/MODEL.md §15).
 *
 * The equilibrium path is the curve R(x, lambda) = 0 in (x, lambda), where
 * lambda is a load parameter (end force Fz, Fs, end moment M, prescribed end
 * displacement uz) or a model parameter set by a callback. Each step
 * predicts along the unit tangent t (weighted norm: the nq coordinates q
 * and lambda_weight * lambda; multipliers carry no weight) and corrects by
 * Newton on the bordered system
 *     [ J    dR/dlambda ] [dx     ]     [ R                          ]
 *     [ W t^T           ] [dlambda] = - [ W t^T (y - y_prev) - ds     ]
 * (J the analytic Jacobian of mft_residual, contact complementarity rows
 * included). The step length adapts (cut on a failed corrector or a tangent
 * turn above ~25 deg, grown after easy steps). Between two points the
 * driver detects
 *   MFT_PT_FOLD    : the lambda component of the tangent changes sign
 *                    (limit point: the load turns);
 *   MFT_PT_BRANCH  : the number of negative reduced-Hessian eigenvalues
 *                    changes without a turn (bifurcation);
 *   MFT_PT_CONTACT : the set of active contacts changes;
 * and locates each by bisection in arclength (to opts.tol_locate), stored
 * as an extra point in path order with its kind. Every point carries its
 * stability (constrained reduced Hessian, mft_stability) and the number of
 * its negative eigenvalues.
 * ==================================================================== */
typedef enum mft_param_kind {
    MFT_PARAM_FZ = 0, MFT_PARAM_FS = 1, MFT_PARAM_M = 2, MFT_PARAM_UZ = 3, MFT_PARAM_USER = 4
} mft_param_kind;
typedef enum mft_point_kind {
    MFT_PT_REGULAR = 0, MFT_PT_START = 1, MFT_PT_FOLD = 2, MFT_PT_BRANCH = 3, MFT_PT_CONTACT = 4,
    MFT_PT_END = 5
} mft_point_kind;
/* Why a path ended (mft_path.stop). */
typedef enum mft_stop_reason {
    MFT_STOP_NONE = 0, MFT_STOP_BOUND = 1, MFT_STOP_STEPS = 2, MFT_STOP_CLOSED = 3,
    MFT_STOP_FAILED = 4, MFT_STOP_CAPACITY = 5, MFT_STOP_USER = 6
} mft_stop_reason;

typedef struct mft_path_point {
    double lambda;      /* load parameter                                        */
    double s;           /* arclength from the start (weighted norm)              */
    double tl;          /* lambda component of the unit tangent (0 at a fold)    */
    int    kind;        /* MFT_PT_*                                              */
    int    stable;      /* 1 stable, 0 unstable, -1 not classified                */
    int    nneg;        /* negative reduced-Hessian eigenvalues (-1 unknown)      */
    int    ndof;        /* dimension of the reduced Hessian                       */
    int    nactive;     /* active contacts (-1: not evaluated, with no_stability
                           and no_contact both set)                              */
    int    iterations;  /* corrector iterations                                  */
    double min_eig;     /* smallest reduced eigenvalue (scaled coordinates)      */
    double reaction;    /* mft_continue: axial end force [N] (the multiplier
                           under displacement control, else Fz)                  */
    double end_uz;      /* mft_continue: axial end displacement [mm]             */
    char   label[20];   /* mft_continue: fold-state label (mft_state_label)      */
    double *x;          /* (nx) state                                             */
} mft_path_point;

typedef struct mft_path {
    int count, cap, nx;
    int status;          /* MFT_OK, or the code of the failure                   */
    int stop;            /* MFT_STOP_*                                           */
    int nfold, nbranch, ncontact; /* located special points                       */
    int nsolves;         /* LU factorizations of the bordered system              */
    mft_path_point *pt;  /* (cap)                                                */
    void *owned;         /* memory owned by the path (mft_path_free)              */
    void *alloc_ctx;     /* allocator user pointer of owned                       */
} mft_path;

typedef struct mft_cont_opts {
    int    max_steps;     /* continuation steps; default 400                      */
    double ds;            /* first step length; default 0.02                      */
    double ds_min;        /* floor of the step cut; default 1e-6                  */
    double ds_max;        /* default 20 * ds                                       */
    double lambda_min, lambda_max; /* stop (with an MFT_PT_END point exactly on
                             the bound) when lambda leaves [min, max]; ignored
                             unless lambda_min < lambda_max                        */
    int    direction;     /* sign of the first dlambda: +1 (default, 0) or -1     */
    double lambda_weight; /* weight of lambda in the arclength; default 1          */
    int    max_iter;      /* corrector iterations; default 12                      */
    double tol_res;       /* max-norm of R; default 1e-10                          */
    double tol_locate;    /* arclength tolerance of special points; default 1e-11 */
    int    no_locate;     /* 1: detect special points but do not locate them      */
    int    no_stability;  /* 1: skip the reduced Hessian (no branch points)       */
    int    stop_closed;   /* 1: stop when the path returns to its start (default 0) */
    int    no_contact;    /* 1: contact changes are not reported as points        */
    int  (*stop)(void *user, double lambda, const double *x); /* may be NULL: a
                             nonzero return ends the path after that point
                             (MFT_STOP_USER)                                       */
    void  *stop_user;
    int    corner_after;  /* > 0: try the corner step (a local parametrisation,
                             see docs/MODEL.md §15) after this many cuts instead
                             of only at ds_min: faster through the kinks of the
                             laws, but near-coincident branches can be swapped;
                             default 0                                             */
} mft_cont_opts;

/* A continuation problem given by callbacks (the MFT model is one instance,
 * mft_continue). x has nx entries; its first nq are coordinates, the rest
 * multipliers. residual: R (nx) and, if J != NULL, J (nx*nx row-major);
 * returns MFT_OK or a negative code. stability (may be NULL: then the reduced
 * Hessian is built from J, with rows nq..nx-1 as equality constraints) fills
 * stable, nneg, ndof, min_eig, and a 64-bit mask of active contacts; dir
 * (nq, may be NULL) gets the eigenvector of the smallest eigenvalue.
 * annotate (may be NULL) adds problem outputs to a stored point. h_lambda:
 * step of the central difference for dR/dlambda (0: 1e-6 (1 + |lambda|); a
 * residual affine in lambda is differenced exactly with any step).
 * dlambda (may be NULL: the central difference) fills rl (nx) with
 * dR/dlambda at (x, lambda), given r = R there; returns MFT_OK or a
 * negative code (mft_continue: exact under displacement control, one
 * difference of step 1 for a load, which R is affine in). */
typedef struct mft_cont_problem {
    int nx, nq;
    int (*residual)(void *user, double lambda, const double *x, double *r, double *J);
    int (*stability)(void *user, double lambda, const double *x, int *stable, int *nneg, int *ndof,
                     double *min_eig, unsigned long long *active, double *dir);
    void (*annotate)(void *user, double lambda, const double *x, mft_path_point *pt);
    double h_lambda;
    void *user;
    void *alloc_ctx;     /* handed to MFT_MALLOC/MFT_FREE (mft_continue: the model's) */
    int (*dlambda)(void *user, double lambda, const double *x, const double *r, double *rl);
} mft_cont_problem;

/* The parameter of mft_continue: which component of `load` lambda sets.
 * MFT_PARAM_UZ implies displacement control; MFT_PARAM_USER calls
 * set(user, lambda, model, load) on a private copy of the model and of
 * `load` before every evaluation: it must set every field it changes from
 * lambda alone (absolute, not incremental). */
typedef struct mft_cont_param {
    int      kind;        /* MFT_PARAM_*                                           */
    mft_load load;        /* the other load components; control taken from kind
                             (MFT_PARAM_USER: from load.control)                   */
    int    (*set)(void *user, double lambda, mft_model *model, mft_load *load);
    void    *user;
} mft_cont_param;

/* Defaults (a zeroed struct or NULL resolves to the same): max_steps 400,
 * ds 0.02, ds_min 1e-6, ds_max 0 (= 20 ds, derived by resolve), direction
 * +1, lambda_weight 1, max_iter 12, tol_res 1e-10, tol_locate 1e-11, the
 * rest 0. resolve: the values the path drivers use, or MFT_ERR_ARG /
 * MFT_ERR_NONFINITE with msg (MFT_MSG_LEN bytes, may be NULL) naming the field. */
MFTDEF mft_cont_opts mft_cont_opts_default(void);
MFTDEF mft_result mft_cont_opts_resolve(const mft_cont_opts *in, mft_cont_opts *out, char *msg);
/* Path storage: bytes for cap points of nx unknowns, init into a caller
 * buffer, or allocate with MFT_MALLOC(.., alloc_ctx) (pair with
 * mft_path_free; pass model->alloc_ctx to use the model's allocator). */
MFTDEF size_t mft_path_size(int nx, int cap);
MFTDEF mft_result mft_path_init(mft_path *path, int nx, int cap, void *buf, size_t bytes);
MFTDEF mft_result mft_path_alloc(mft_path *path, int nx, int cap, void *alloc_ctx);
MFTDEF void   mft_path_free(mft_path *path);
/* Trace the path of a callback problem from (x0, lambda0); x0 need not be
 * converged (it is corrected at lambda0 first). Points: the start
 * (MFT_PT_START), the regular steps, the located special points in path
 * order, the bound (MFT_PT_END). Bounded by max_steps and the capacity;
 * on a failure every point traced so far is kept, path->status and
 * path->stop say why. Returns path->status. */
MFTDEF mft_result mft_continue_problem(const mft_cont_problem *problem, double lambda0, const double *x0,
                                       const mft_cont_opts *opts, mft_path *path);
/* The same on the MFT model (mft_residual, mft_stability), x0 sized for the
 * control of the parameter (mft_model_nx). */
MFTDEF mft_result mft_continue(const mft_model *model, const mft_cont_param *param, double lambda0,
                               const double *x0, const mft_cont_opts *opts, mft_path *path);
/* The path's corrector at fixed lambda: x (nx, in place) corrected to an
 * equilibrium at lambda by plain Newton on the bordered system (the start
 * of every path; no line search), at most opts->max_iter iterations to
 * opts->tol_res (max-norm of R), given up when |R| > 1e8 or, after 6
 * iterations, > 1e-4 (cycling between the pieces of a law): a start that
 * fails costs a few iterations. Its basins are not mft_newton's (whose
 * line search pulls a start toward lower |R|). *iterations (may be NULL)
 * gets the count. Returns MFT_OK, MFT_ERR_NOT_CONVERGED or MFT_ERR_SINGULAR
 * (x is then the last iterate), MFT_ERR_ARG / MFT_ERR_NONFINITE for bad
 * input. */
MFTDEF mft_result mft_cont_solve(const mft_model *model, const mft_cont_param *param, double lambda, double *x,
                                 const mft_cont_opts *opts, int *iterations);
/* Branch switching: from a located MFT_PT_BRANCH point of `from`, start a
 * new path along the critical eigenvector (sign +1 or -1: the reduced-
 * Hessian mode whose eigenvalue is nearest zero there) instead of the
 * traced branch. */
MFTDEF mft_result mft_continue_branch(const mft_model *model, const mft_cont_param *param, const mft_path *from,
                                      int point, int sign, const mft_cont_opts *opts, mft_path *path);
/* The snap at a fold point of a force-controlled path: the load held at the
 * fold (pushed past it by rel_overload * |lambda|, default 1e-6 when <= 0),
 * the state perturbed along the path tangent beyond the fold and relaxed
 * (pseudo-transient Newton with a 20000-iteration budget: the flow passes
 * the ghost of the vanished equilibrium slowly, docs/MODEL.md §15; then
 * mft_relax_stable's escape from a saddle):
 * x_target (nx) is the stable equilibrium the structure jumps to at
 * *lambda_target. Returns MFT_OK, MFT_ERR_ARG if the point is not a fold,
 * or the relaxation's failure code. */
MFTDEF mft_result mft_cont_jump(const mft_model *model, const mft_cont_param *param, const mft_path *path,
                                int point, double rel_overload, double *x_target, double *lambda_target);


/* ======================================================================
 * 15 >>dynamic : inertia and the implicit time integrator (S3, S4, Fig. S2.C).
 * ==================================================================== */
/* Inertia (S3). The global position of a material point r0 (standard-frame
 * reference coordinates [z, s] of element e of module m, element 1 = the
 * quadrilateral A-B-C-D, element 2 = the triangle E-F-G, a mirrored module
 * reflects s) is affine in r0 for fixed q: r = G(q) [r0; 1], G = 2x3, built
 * from the chain factors of every upstream interface (chain-transported, so a
 * swinging free end carries the inertia of every module downstream). Hence
 *   M_ij(q) = mu sum_elements tr(G_i^T G_j S_e),  G_i = dG/dq_i,
 * with S_e = int [r0;1][r0;1]^T dA (area, first and second moments of the
 * element polygon, closed form). docs/DYNAMICS.md.
 * MFT_DYN_MU_DEFAULT: TPU shell, density 1.2e-9 N s^2/mm^4 (1.2 g/cm^3) times
 * thickness 0.5 mm = 6.0e-10 N s^2/mm^3 (a choice: Table S1 gives none). */
#define MFT_DYN_MU_DEFAULT 6.0e-10

/* Moment matrix of element e (1 or 2) in standard reference coordinates:
 * S = [[Izz, Izs, Sz], [Izs, Iss, Ss], [Sz, Ss, A]] (row-major 3x3). */
MFTDEF mft_result mft_element_moments(const mft_model *model, int e, double S[9]);
/* Mass matrix Mq (nq*nq, row-major) at q for surface density mu [N s^2/mm^3]
 * (mu == 0 => MFT_DYN_MU_DEFAULT; negative or NaN mu is MFT_ERR_ARG). dM (nq*nq*nq, may be NULL) receives
 * dM[(k*nq + i)*nq + j] = dM_ij/dq_k. Either output may be NULL. */
MFTDEF mft_result mft_mass_matrix(const mft_model *model, const double *q, double mu, double *Mq, double *dM,
                                  void *work);
/* Kinetic energy *T = 1/2 v^T M(q) v. MFT_OK, MFT_ERR_ARG (NULL argument, mu
 * negative or NaN) or MFT_ERR_NOMEM; *T is NaN unless MFT_OK. */
MFTDEF mft_result mft_kinetic_energy(const mft_model *model, const double *q, const double *v, double mu,
                                     double *T, void *work);
/* Generalised inertia force f (nq) = d/dt(dT/dv) - dT/dq = M(q) a + c(q, v),
 * c_i = mu int (dr/dq_i) . (d2r/dq2 [v, v]) dA (Coriolis/centrifugal terms,
 * exact from the second derivatives of r). a may be NULL (taken as 0). */
MFTDEF mft_result mft_inertia_force(const mft_model *model, const double *q, const double *v, const double *a,
                                    double mu, double *f, void *work);
/* Jacobian of the inertia force: Jq (nq*nq, row-major, may be NULL)
 * receives df_i/dq_k at fixed v and a, Jv (may be NULL) df_i/dv_k = dc_i/dv_k
 * (df/da is M). Analytic (docs/DYNAMICS.md §2) but for the third derivatives
 * of the chain factors in their own coordinates, which are central
 * differences of their analytic second derivatives. v, a may be NULL (0). */
MFTDEF mft_result mft_inertia_jacobian(const mft_model *model, const double *q, const double *v, const double *a,
                                       double mu, double *Jq, double *Jv, void *work);
/* work of the four inertia functions above: NULL (allocate with the
 * model's ctx) or mft_inertia_workspace_size(model) bytes. */
MFTDEF size_t mft_inertia_workspace_size(const mft_model *model);

/* Implicit time integration (S4, Fig. S2.C): generalized-alpha in the
 * Arnold-Bruls form for index-3 constrained systems. At every step the full
 * augmented residual at t_{n+1} (mft_residual: potential, g_C, g_F, the SFB
 * contact rows, the end-displacement row) plus the inertia M(q)qdd + c(q,v)
 * and the fold damping is driven to zero by Newton (same back ends as
 * mft_newton through opts.newton.solver). The step is halved when Newton fails
 * or a step moves a coordinate by more than dq_max, and doubled again after
 * grow_after successes: snap-throughs are resolved on their own time scale. */
typedef struct mft_dyn_opts {
    double t_end;       /* final time [s]; default 1                                  */
    int    n_out;       /* outputs at t_end*k/n_out, k = 1..n_out; default 100        */
    const double *t_out; /* (n_t_out) optional explicit increasing output times > 0;
                           overrides t_end/n_out                                      */
    int    n_t_out;
    double h_max;       /* largest time step [s]; default the output interval         */
    int    max_halvings;/* halvings of h_max allowed; default 24                      */
    int    grow_after;  /* successes before h is doubled again; default 3             */
    int    no_impact;   /* 1: plain generalized-alpha through contact closures. 0
                           (default): when a contact closes during a step the
                           velocity is projected on the admissible velocities (a
                           perfectly inelastic impact, the loss is booked in
                           dissipated) and the integrator restarts from a consistent
                           acceleration; without it impacts pump energy in        */
    int    jacobian;    /* 0: exact Newton (analytic inertia Jacobian, damping
                           q-partials by differences, default); 1: modified Newton (beta' M +
                           gamma' C only: cheaper per iteration, slower at impacts)   */
    double dq_max;      /* largest change of any coordinate in one step; default 0.2  */
    double rho_inf;     /* spectral radius at infinite frequency, in [0,1]; default 0
                           (asymptotic annihilation: unresolved modes die in one or
                           two steps, the safe choice for large steps through snaps
                           and contacts; intermediate values can lock into period-2
                           contact chatter there, docs/DYNAMICS.md). 1 is the
                           trapezoidal rule (no numerical dissipation); outside
                           [0, 1] is an error                                         */
    double mu;          /* surface density; 0 => MFT_DYN_MU_DEFAULT                   */
    double c_helic[MFT_MAX_MODULES]; /* (N) viscous rate coefficient of the helical
                           fold of module m [N s/mm^3]; default 0: Rayleigh function
                           1/2 c int_0^L wdot(x)^2 dx                                 */
    double c_circ[MFT_MAX_MODULES];  /* (N-1) same for the circular fold of interface j */
    mft_load load_start; /* load at t = 0 (default zero)                              */
    mft_load load_end;   /* load at t = t_end, linear in between (F(t) = Fdot t)      */
    void (*load_fn)(void *user, double t, mft_load *out); /* overrides the ramp; may be NULL */
    mft_newton_opts newton; /* solver, max_iter (default 20), tol_res, tol_step, lm    */
    const double *x0;   /* (nx) initial state; NULL => mft_reference()                */
    const double *v0;   /* (nq) initial velocity; NULL => rest                        */
    void (*progress)(void *user, int k, int n_out); /* may be NULL                    */
    void  *user;
    int    max_steps;   /* cap on time-step attempts (accepted + rejected) over the
                           run; default 1000000; reaching it stops the run with
                           MFT_ERR_LIMIT, records so far kept                         */
} mft_dyn_opts;

typedef struct mft_dyn_record {
    double       t;
    mft_load     load;
    mft_energies e;          /* helical, connector, contact; e.external = -F.(P-P0)  */
    double       kinetic;    /* 1/2 v^T M v [N mm]                                   */
    double       work;       /* external work done since t = 0 (trapezoidal in t)    */
    double       dissipated; /* energy taken by the fold damping and the inelastic
                                contact impacts since t = 0                          */
    double       balance;    /* kinetic + helical + connector - work + dissipated      */
    mft_end      end;
    int          steps, iterations, halvings, impacts; /* since the previous output  */
    double       h_min;      /* smallest step used since the previous output          */
    double      *x;          /* (nx) coordinates and multipliers                      */
    double      *v;          /* (nq) velocities                                       */
    double      *nodes;      /* (N*7*2) global nodes                                  */
} mft_dyn_record;

typedef struct mft_dyn_history {
    int             count, cap, nx, nq, N;
    int             status;   /* MFT_OK, or the code of the step that failed          */
    double          failed_t; /* time at which the run stopped (-1 if it did not)      */
    int             total_steps, total_iterations;
    int             ref_status; /* status of mft_reference (when x0 == NULL)          */
    mft_dyn_record *rec;      /* (cap) record 0 = initial state                        */
    void           *owned;
    void           *alloc_ctx; /* allocator user pointer of owned (model's)           */
    char            msg[MFT_MSG_LEN]; /* why the run stopped ("" on success)          */
} mft_dyn_history;

/* Defaults (a zeroed struct or NULL resolves to the same): t_end 1, n_out 100,
 * h_max 0 (= the shortest output interval, derived by resolve), max_halvings
 * 24, grow_after 3, dq_max 0.2, rho_inf 0, mu MFT_DYN_MU_DEFAULT, newton as
 * mft_newton_opts_default() but max_iter 20, max_steps 1000000. */
MFTDEF mft_dyn_opts mft_dyn_opts_default(void);
/* The values mft_dynamic uses (h_max derived when 0), or an error naming the
 * field (MFT_ERR_ARG, _NONFINITE, _CONTROL). */
MFTDEF mft_result mft_dyn_opts_resolve(const mft_dyn_opts *in, mft_dyn_opts *out, char *msg);
MFTDEF size_t mft_dyn_history_size(const mft_model *model, int control, int cap);
MFTDEF mft_result mft_dyn_history_init(mft_dyn_history *h, const mft_model *model, int control, int cap,
                                       void *buf, size_t bytes);
MFTDEF mft_result mft_dyn_history_alloc(mft_dyn_history *h, const mft_model *model, int control, int cap);
MFTDEF void   mft_dyn_history_free(mft_dyn_history *h);
/* Run from the initial state to the last output time; cap >= outputs + 1.
 * A step that fails even at the smallest step size stops the run: hist->status
 * and hist->failed_t say why and every record so far is kept. work: NULL
 * (allocate with the model's ctx) or mft_dynamic_workspace_size(model,
 * opts->load_end.control) bytes aligned as malloc's: with it the run
 * allocates nothing up to MFT_DENSE_WS_MAX_N (64) modules. */
MFTDEF size_t mft_dynamic_workspace_size(const mft_model *model, int control);
MFTDEF mft_result mft_dynamic(const mft_model *model, const mft_dyn_opts *opts, mft_dyn_history *hist, void *work);
/* Write a dynamic history as CSV (one row per record; coordinates as in
 * mft_history_write_csv, then their velocities v_*). MFT_OK, MFT_ERR_ARG or
 * MFT_ERR_IO. */
MFTDEF mft_result mft_dyn_history_write_csv(const char *path, const mft_model *model, const mft_dyn_history *h);

/* ======================================================================
 * 16 >>studies : fold-state sweeps, transition graphs, distributions, maps
 * (S9, S11, S12).
 * ==================================================================== */
/* A stable state found by the sweep. bits in S11 order (free end -> base:
 * helical N-1, circular N-2, helical N-2, ..., circular 0, helical 0);
 * code = the bits as a binary number (first bit most significant), so the
 * hex label is code printed in hex with whole digits. */
#define MFT_STATE_MAX_X (9 * MFT_MAX_MODULES)
typedef struct mft_state {
    int                nbits;
    int                bits[2 * MFT_MAX_MODULES];
    unsigned long long code;
    char               label[20];
    int                nx;                 /* force-control unknowns             */
    double             x[MFT_STATE_MAX_X]; /* (nx) q, multipliers               */
    mft_end            end;                /* end outputs at zero load           */
    double             energy;             /* internal energy [N mm]             */
    double             min_eig;            /* smallest reduced eigenvalue        */
    int                seeds;              /* combinations that relaxed here     */
    int                first_seed;         /* code of the first such combination */
    int                twin;               /* 1: another kept state has this label */
} mft_state;

typedef struct mft_sweep_opts {
    double          tol_merge;   /* max |dq| for "same configuration"; default 1e-5;
                                    newton.tol_res defaults to 1e-7 here          */
    int             no_perturb;  /* 1: do not perturb saddles along the unstable mode */
    double          perturb;     /* max |dq| of that perturbation; default 0.02       */
    mft_newton_opts newton;      /* relaxation options (relax forced to 1);
                                    max_iter default 400                             */
    double          max_angle;   /* admissibility: a state with any |phi| above this
                                    is dropped (counted in ninadmissible); default
                                    pi/2: past a quarter turn an element would pass
                                    through its neighbours, which the end-point
                                    contacts of S7 cannot see; < 0: keep all       */
} mft_sweep_opts;

typedef struct mft_sweep_info {
    int ncombos;      /* 2^nbits                                         */
    int nconverged;   /* relaxations that converged                       */
    int nsaddle;      /* relaxations that ended on an unstable equilibrium */
    int nrescued;     /* ... of which a perturbation found a stable state  */
    int nfailed;      /* relaxations that did not converge                 */
    int ntwins;       /* labels held by two or more distinct configurations */
    int ninadmissible;/* stable states dropped by max_angle               */
    char msg[MFT_MSG_LEN]; /* on a negative return: why                   */
} mft_sweep_info;

/* Wedge moment h(w) = int_0^w s f(s) ds of a law (docs/MODEL.md §2c (b)): a helical
 * fold whose elongation grows linearly along it is stationary where h = 0. */
MFTDEF double mft_law_wedge_moment(const mft_law *law, double w);
/* Bit index (S11 order) of module m's helical fold / interface j's circular fold. */
MFTDEF int mft_fold_bit_helical(const mft_model *model, int m);
MFTDEF int mft_fold_bit_circular(const mft_model *model, int j);
/* Initial point x (force-control size) for a fold-state combination: closed
 * folds near w = 0, open folds toward the law's open stable phase. code holds
 * the bits (bit nbits-1-i of code = bits[i]). Returns MFT_OK. */
MFTDEF mft_result mft_sweep_seed(const mft_model *model, unsigned long long code, double *x);
/* Relax x into a nearby equilibrium under load (NULL = unloaded, force
 * control; under MFT_CONTROL_DISP x has the extra multiplier) and classify
 * it. If the pseudo-transient run does not converge it is retried from the
 * start with Newton + line search (core fallback, whose relaxation goes on
 * from where the first run stopped: on a failure x is the iterate of one
 * relaxation from the start with 4 x newton.max_iter). Angles are wrapped into
 * (-pi, pi]. On a saddle, perturb along the unstable mode (both signs,
 * opts->perturb) and relax again unless no_perturb. Returns MFT_OK when x
 * converged, with *stable (may be NULL) = 1 for a stable equilibrium and 0
 * for a saddle, or a negative code (then *stable = 0). */
/* Defaults (a zeroed struct or NULL resolves to the same): tol_merge 1e-5,
 * perturb 0.02, max_angle pi/2, and the sweep's own relaxation settings
 * newton.max_iter 400, newton.tol_res 1e-7, newton.relax forced to 1 (the
 * rest as mft_newton_opts_default()). */
MFTDEF mft_sweep_opts mft_sweep_opts_default(void);
MFTDEF mft_result mft_sweep_opts_resolve(const mft_sweep_opts *in, mft_sweep_opts *out, char *msg);
MFTDEF mft_result mft_relax_stable(const mft_model *model, const mft_load *load, double *x,
                                   const mft_sweep_opts *opts, int *stable, mft_stability_info *si,
                                   int *rescued);
/* All 2^n combinations (n = 2N-1 <= 30, N <= 15): seed, relax, keep the stable ones,
 * merge duplicates. states: caller array of cap entries; combo_state
 * (2^n, may be NULL) receives the kept state index of each combination or -1.
 * *nstates receives the number of stable states kept (also on a failure: the
 * states found so far). Returns MFT_OK or a negative code (MFT_ERR_CAPACITY
 * if more than cap states). work: NULL (allocate with the model's ctx) or
 * mft_sweep_workspace_size(model) bytes aligned as malloc's: with it the
 * sweep allocates nothing (the size is 0 when 2N-1 > 30). */
MFTDEF size_t mft_sweep_workspace_size(const mft_model *model);
MFTDEF mft_result mft_sweep(const mft_model *model, const mft_sweep_opts *opts, mft_state *states, int cap,
                            int *nstates, int *combo_state, mft_sweep_info *info, void *work);
/* Label <-> bits: parse a hex label into nbits bits (S11 order). */
MFTDEF mft_result mft_label_to_bits(const char *label, int nbits, int *bits);
/* *index = the index of the first state with this label: MFT_OK, or
 * MFT_ERR_NOT_FOUND (*index = -1), or MFT_ERR_ARG. */
MFTDEF mft_result mft_state_find(const mft_state *s, int n, const char *label, int *index);
/* Number of open helical folds of a state. */
MFTDEF int mft_state_open_helical(const mft_model *model, const mft_state *s);
/* Hamming-1 graph: edges[2e], edges[2e+1] (i < j), *nedges of them (at most
 * cap). MFT_OK, MFT_ERR_ARG, or MFT_ERR_CAPACITY if more than cap. */
MFTDEF mft_result mft_graph_hamming(const mft_state *s, int n, int *edges, int cap, int *nedges);
/* Shortest path (BFS) over edges (directed = 0: both ways). path receives the
 * state indices from -> to, *len of them (0 if unreachable). alloc_ctx: the
 * allocator user pointer of its scratch memory. MFT_OK, MFT_ERR_ARG,
 * MFT_ERR_NOMEM, or MFT_ERR_CAPACITY if the path has more than cap nodes. */
MFTDEF mft_result mft_graph_shortest_path(int n, const int *edges, int ne, int directed, int from, int to,
                                          int *path, int cap, int *len, void *alloc_ctx);

/* Mechanical transitions (beyond the Hamming graph). */
typedef enum mft_ramp_kind {
    MFT_RAMP_FORCE_UP = 0, MFT_RAMP_FORCE_DOWN = 1, MFT_RAMP_DISP_UP = 2, MFT_RAMP_DISP_DOWN = 3
} mft_ramp_kind;
typedef struct mft_transition {
    int    from, to;     /* state indices; to = -1: landed in no listed state    */
    int    ramp;         /* MFT_RAMP_*                                          */
    double load;         /* switching end force [N] or end displacement [mm]    */
    int    nflip;        /* folds that changed in the snap (>1: avalanche)       */
    char   label[20];    /* fold-state label right after the snap (under load)   */
    int    unconverged;  /* 1: the relaxation under load did not converge (the
                            label is that of its last iterate; a tie of contact
                            end elongations, docs/STUDIES.md §10); the unloaded
                            state is still converged and matched           */
} mft_transition;
typedef struct mft_ramp_opts {
    double fmax;      /* force ramp range [N]; default 3                          */
    double umax;      /* displacement ramp range [mm]; default 8                  */
    int    nsteps;    /* steps over the range; default 60                         */
    int    nbisect;   /* bisections of the switching load; default 6              */
    int    ramps;     /* bit mask of (1 << MFT_RAMP_*); 0 = all four               */
    mft_sweep_opts sweep;
} mft_ramp_opts;
/* Defaults (zeroed or NULL the same): fmax 3, umax 8, nsteps 60, nbisect 6,
 * ramps all four, sweep as mft_sweep_opts_default(). */
MFTDEF mft_ramp_opts mft_ramp_opts_default(void);
MFTDEF mft_result mft_ramp_opts_resolve(const mft_ramp_opts *in, mft_ramp_opts *out, char *msg);
/* From each state ramp the end load until the fold state changes; unload the
 * landed configuration back to zero load and match it among states. Writes up
 * to cap transitions, *nout of them (also on a failure: those found so far).
 * MFT_OK or a negative code (MFT_ERR_CAPACITY if more than cap). */
MFTDEF mft_result mft_transitions(const mft_model *model, const mft_state *s, int n, const mft_ramp_opts *opts,
                                  mft_transition *out, int cap, int *nout);

/* Outputs. theta_ref > 0 normalises the end slope of the node colours. */
MFTDEF mft_result mft_states_write_csv(const char *path, const mft_model *model, const mft_state *s, int n,
                                       double theta_ref, double l0);
MFTDEF mft_result mft_graph_write_dot(const char *path, const mft_state *s, int n, const int *edges, int ne,
                                      const mft_transition *tr, int ntr, double theta_ref, const char *title);
MFTDEF mft_result mft_graph_write_svg(const char *path, const mft_state *s, int n, const int *edges, int ne,
                                      const mft_transition *tr, int ntr, double theta_ref, const char *title);
/* Equal-weight histogram of v (n values) over [lo, hi) in nbins bins (values
 * outside or NaN are not counted). MFT_ERR_ARG for nbins < 1, an empty or
 * non-finite range, or n < 0 (counts zeroed when they can be). */
MFTDEF mft_result mft_histogram(const double *v, int n, double lo, double hi, int nbins, int *counts);
/* Deflated Newton (Farrell, Birkisson and Funke 2015): Newton on
 * M(q) r(x) with M = prod_i (1/|q - q_i|^2 + 1) over nroots known roots
 * (roots[i*ld + k], k < nq), so that converging to a known root is
 * penalised and the iteration finds another equilibrium, stable or not.
 * The step is the Newton step scaled by 1/(1 - grad(log M).dq). opts: max_iter
 * (default 60), tol_res (default 1e-9), tol_step; relax and solver ignored
 * (built-in LU). Returns MFT_OK, MFT_ERR_NOT_CONVERGED or another code.
 * work: NULL (allocate with the model's ctx) or
 * mft_newton_deflated_workspace_size(nx) bytes (nx for load->control). */
MFTDEF size_t mft_newton_deflated_workspace_size(int nx);
MFTDEF mft_result mft_newton_deflated(const mft_model *model, const mft_load *load, double *x, const double *roots,
                                      int nroots, int ld, const mft_newton_opts *opts, mft_solve_info *info,
                                      void *work);

#ifndef MFT_NO_CALIBRATION /* the whole calibration layer can be left out */
/* ======================================================================
 * 17 >>calibration : measured data files, S10 calibration and the
 * effect loop. Declarations.
 *
 * Data file (docs/CALIBRATION.md section 1): set-up lines "# key: value"
 * (structure, folds, modules, R, l, beta_deg, control, gravity, noise_sd,
 * specimen; a length may carry its unit, "R: 2 mm"; other keys are kept and
 * reported as ignored; a "#" line without a colon is a comment), or a
 * machine's text preamble holding "Key: value" lines; then one header line
 * naming the columns through an alias list or the columns option (trial,
 * specimen, t, F, u, ur, theta; any order, any subset holding F and u),
 * optionally a units row, then one sample per row. Fields are separated by
 * ',', ';' or tab (found from the header), may be quoted, and numbers may
 * use a decimal comma when the separator is not ','. Rows of one trial are
 * contiguous and t increases strictly within a trial. Numbers are read in
 * the "C" format whatever the locale.
 *
 * Circular Folded Tube (CFT) forward model: n circular folds in series,
 * each a BiPlan of length Lc = 2 pi R with uniform opening w_i, loaded by
 * the axial force F (tension positive). Fold i (i = 0 at the clamp) obeys
 *   a Lc f(w_i - w0) + c dw_i/dt + Q_i = Fe_i,   w_i >= 0 (contact),
 *   dQ_i/dt = a Lc kv dw_i/dt - Q_i/tau                        (creep),
 *   Fe_i = play(F + s_g W (n - i), Ff)                 (gravity, friction),
 *   u = sum_i w_i + C F + d0                    (compliance, sensor offset),
 * with the law f of section 2 and a the specimen force scale. Implicit
 * Euler in time; the root of the piecewise-linear step equation is found by
 * marching from the previous opening in the direction of the force
 * imbalance, so each fold stays on its branch and snaps when the branch
 * ends. Without c and kv the model is rate independent (one solve per
 * sample).
 *
 * MFT data (structure: mft): the laws are held fixed (calibrated on CFT
 * data first, mft_cal_opts.mft_circ / mft_helic) and the quasi-static
 * MFT of sections 4-14 built from them (mft_cal_mft_simulate) is compared
 * with the measurements; the loop fits specimen force scales and the
 * effects an MFT admits here (compliance, sensor_offset).
 * ==================================================================== */
#define MFT_CAL_MAX_FOLDS   64
#define MFT_CAL_MAX_SPEC    32
#define MFT_CAL_MAX_PARAMS  176 /* 5 law + 5 per specimen (32) + 8 effects */
#define MFT_CAL_MAX_IGNORED 16
#define MFT_CAL_MAX_STEP_IDS 64 /* trial numbers a "command: stepwise" key lists */

typedef enum mft_cal_column {
    MFT_CAL_COL_TRIAL, MFT_CAL_COL_SPECIMEN, MFT_CAL_COL_T, MFT_CAL_COL_F,
    MFT_CAL_COL_U, MFT_CAL_COL_UR, MFT_CAL_COL_THETA, MFT_CAL_COL_COUNT
} mft_cal_column;

typedef enum mft_cal_gravity {
    MFT_CAL_GRAVITY_NONE, MFT_CAL_GRAVITY_FREE_END_DOWN, MFT_CAL_GRAVITY_FREE_END_UP,
    MFT_CAL_GRAVITY_HORIZONTAL, MFT_CAL_GRAVITY_COUNT
} mft_cal_gravity;

/* A parsed data set (one file, or several files read as one). Owned by the
 * caller; free with mft_cal_data_free. Only the columns present in the
 * files are allocated (col[c] == NULL otherwise). Values are stored in mm,
 * N, s and rad whatever units the file used (see unit_factor). */
typedef struct mft_cal_data {
    int    structure;          /* 0 = cft (default), 1 = mft               */
    int    folds, modules;     /* 0 when not declared                      */
    double R, l, beta_deg;     /* 0 when not declared                      */
    int    control;            /* 0 = force (default), 1 = displacement    */
    int    gravity;            /* mft_cal_gravity, default NONE            */
    double noise_sd;           /* declared noise SD [mm], < 0 if absent    */
    int    n;                  /* number of samples                        */
    int    has[MFT_CAL_COL_COUNT];     /* column present in the file(s)     */
    double *col[MFT_CAL_COL_COUNT];    /* (n) each, NULL when absent        */
    int    ntrial;             /* trials (contiguous row groups)           */
    int   *trial_start;        /* (ntrial + 1) first row of each trial     */
    int   *trial_id;           /* (ntrial) trial number from the file      */
    int   *trial_spec;         /* (ntrial) index into spec_id              */
    int   *trial_stepwise;     /* (ntrial) 1: a stepwise command (the
                                  "command" key): the input of each sample
                                  held over the interval that ends at it;
                                  0: a ramp between samples               */
    int    nspec;
    int   *spec_id;            /* (nspec) specimen numbers (see spec_source) */
    int    nignored;           /* ignored keys/columns (first 16 stored)   */
    char   ignored[MFT_CAL_MAX_IGNORED][48];
    int    err_line;           /* on MFT_ERR_PARSE: 1-based line, 0 = none */
    char   msg[160];       /* on failure: the reason                   */
    void  *alloc_ctx;
    void  *mem_d, *mem_i;      /* private: the two allocations            */
    /* how the file was read (set by every successful parse) */
    int    err_field;          /* on MFT_ERR_PARSE: 1-based field, 0 = line */
    int    err_file;           /* mft_cal_load_files: failing file, -1 none */
    int    nfiles;             /* files read into this data set            */
    char   sep;                /* field separator: ',', ';' or '\t'        */
    int    decimal_comma;      /* 1: numbers were written with ',' marks   */
    int    spec_source;        /* mft_cal_spec_source                      */
    char   colname[MFT_CAL_COL_COUNT][32]; /* header name read as column c */
    double unit_factor[MFT_CAL_COL_COUNT]; /* file value x factor x sign =
                                             stored value                */
    int    key_line_[16];      /* private: line of each set-up key         */
    int    command_;           /* private: "command" key, 1 stepwise       */
    int    nstep_ids_;         /* private: its trial numbers (0: all)      */
    int    step_ids_[MFT_CAL_MAX_STEP_IDS];
    int    header_line_;       /* private: line of the header              */
    int    sign_key_;          /* private: file's "sign:" key, -1 compression positive */
} mft_cal_data;

/* Where the specimen numbers came from. */
typedef enum mft_cal_spec_source {
    MFT_CAL_SPEC_NONE,         /* no specimen column or key: specimen 0    */
    MFT_CAL_SPEC_COLUMN,       /* the specimen column                      */
    MFT_CAL_SPEC_KEY,          /* a "specimen: N" line in the preamble     */
    MFT_CAL_SPEC_FILE          /* several files: the file's number 1, 2, ... */
} mft_cal_spec_source;

/* How to read a file (a zeroed struct, or NULL, reads the documented
 * format with the alias list of docs/CALIBRATION.md). */
typedef struct mft_cal_read_opts {
    /* "t=Time,u=Extension,F=Load": the header name (case-insensitive, any
     * unit suffix "(mm)" or "[mm]" dropped) read as each column; columns
     * not named here are found through the alias list. NULL: aliases only. */
    const char *columns;
    /* "compression-positive" (F and u negated: fixtures that report
     * compression and shortening positive) or a list such as "F=-1,u=-1"
     * over F, u, ur, theta. NULL: signs as in the file. */
    const char *sign;
    /* set-up keys for files whose preamble lacks them or names them
     * otherwise: "folds=3,R=2 mm,control=displacement" (KEY=VALUE pairs
     * separated by ',' or ';', keys and values as the set-up keys of
     * docs/CALIBRATION.md section 1, specimen and sign excepted). A value
     * given here wins over the file's. NULL: the files' keys only. */
    const char *setup;
} mft_cal_read_opts;

/* Parse len bytes of text (need not be NUL-terminated). On MFT_ERR_PARSE,
 * d->err_line (and err_field) and d->msg say where and why; nothing
 * stays allocated. On MFT_OK free with mft_cal_data_free. */
MFTDEF mft_result mft_cal_parse(mft_cal_data *d, const char *text, size_t len, void *alloc_ctx);
/* The same with reading options (ro may be NULL; a malformed option string
 * gives MFT_ERR_ARG with msg naming it). */
MFTDEF mft_result mft_cal_parse_ex(mft_cal_data *d, const char *text, size_t len,
                             const mft_cal_read_opts *ro, void *alloc_ctx);
/* Read and parse a file (MFT_ERR_IO with msg set if it cannot be read:
 * missing, a directory, unreadable; MFT_ERR_ARG for a NULL argument). */
MFTDEF mft_result mft_cal_load(mft_cal_data *d, const char *path, void *alloc_ctx);
MFTDEF mft_result mft_cal_load_ex(mft_cal_data *d, const char *path, const mft_cal_read_opts *ro,
                            void *alloc_ctx);
/* Several files (one per specimen, or any split) read as one data set, in
 * the order given. The set-up keys declared in several files must agree and
 * the files must hold the same measured columns (t, F, u, ur, theta). A
 * file without a specimen column or "specimen:" key is specimen k (1-based
 * position in paths). On failure d->err_file is the index of the file. */
MFTDEF mft_result mft_cal_load_files(mft_cal_data *d, int nfiles, const char *const *paths,
                               const mft_cal_read_opts *ro, void *alloc_ctx);
MFTDEF void mft_cal_data_free(mft_cal_data *d);

/* Candidate effects, named exactly as in the output. */
typedef enum mft_cal_effect {
    MFT_CAL_DAMPING, MFT_CAL_FRICTION, MFT_CAL_GRAVITY, MFT_CAL_REST_OFFSET,
    MFT_CAL_COMPLIANCE, MFT_CAL_CREEP, MFT_CAL_SENSOR_OFFSET, MFT_CAL_EFFECT_COUNT
} mft_cal_effect;
MFTDEF const char *mft_cal_effect_name(int effect); /* "damping", ... */

/* Effect parameters (index into mft_cft_model.effect). */
typedef enum mft_cal_param {
    MFT_CAL_P_DAMPING,       /* c   [N s/mm] viscous fold force c dw/dt      */
    MFT_CAL_P_FRICTION,      /* Ff  [N] Coulomb fold force (play half-width) */
    MFT_CAL_P_WEIGHT,        /* W   [N] weight of one ring element           */
    MFT_CAL_P_REST_OFFSET,   /* w0  [mm] stress-free fold opening            */
    MFT_CAL_P_COMPLIANCE,    /* C   [mm/N] series spring compliance          */
    MFT_CAL_P_CREEP_K,       /* kv  [N/mm^2] relaxing stiffness per length  */
    MFT_CAL_P_CREEP_TAU,     /* tau [s] relaxation time (> 0 when kv != 0)  */
    MFT_CAL_P_SENSOR_OFFSET, /* d0  [mm] constant displacement offset        */
    MFT_CAL_P_COUNT
} mft_cal_param;

typedef struct mft_cft_model {
    mft_law law;               /* fold law, force per unit fold length     */
    int     folds;             /* n, 1..MFT_CAL_MAX_FOLDS                  */
    int     control;           /* 0 force: in = F, out = u; 1 displacement:
                                  in = crosshead position, out = F         */
    int     start_open;        /* folds (from the clamp) started on the open
                                  branch at the first sample, 0..folds     */
    double  R;                 /* fold length is 2 pi R [mm]               */
    double  force_scale;       /* specimen factor a (0 means 1)            */
    double  gravity_sign;      /* +1 free end down, -1 free end up, 0 none */
    double  effect[MFT_CAL_P_COUNT];
    int     substeps;          /* with damping/creep: at most 2^substeps
                                  implicit-Euler steps per sample interval,
                                  chosen by step doubling (0 -> 6)        */
    int     stepwise;          /* 1: a stepwise command: in[i] is applied
                                  over the whole interval (t[i-1], t[i]]
                                  (a step just after each sample); 0: a
                                  ramp, steps read off the record (below) */
} mft_cft_model;

/* Simulate one trial from its first sample, t (n) strictly increasing or
 * NULL (rate-independent only). Force control (m->control 0): in = F (n)
 * applied, a straight ramp between samples (a step just after the earlier
 * sample where the record holds the level before and after: a stepwise
 * command; every interval a step with m->stepwise), out = u (n). Displacement
 * control (1): in = crosshead position x (n), linear between samples (a
 * step the same way as the force of a stepwise command), out
 * = F (n); x = sum w + C F + d0 with the machine compliance C in series, so
 * a fold can sit on its negative-stiffness segment while the rest of the
 * chain holds it (friction is not modelled here: MFT_ERR_UNSUPPORTED); a
 * crosshead driven past full fold contact against a rigid machine (C = 0)
 * meets a contact stiffness of 1000 a Lc k1 per fold.
 * w (n x folds, row-major) may be NULL. MFT_ERR_NONFINITE on a non-finite
 * input or result. */
MFTDEF mft_result mft_cft_simulate(const mft_cft_model *m, int n, const double *t, const double *in,
                            double *out, double *w);

/* Generic nonlinear least squares (Levenberg-Marquardt, forward-difference
 * Jacobian). resid(user, theta, changed, r) writes the m residuals and
 * returns MFT_OK (a negative value rejects the point); changed is the only
 * index of theta moved since the last call with changed == -1 (a Jacobian
 * column), or -1. step (np) are the difference steps; a zero step holds
 * that parameter fixed (its row and column of cov_unscaled are zero and the
 * rank and condition refer to the free parameters). */
typedef int (*mft_cal_resid_fn)(void *user, const double *theta, int changed, double *r);
typedef struct mft_cal_lsq_info {
    int    iterations;         /* LM iterations used                        */
    double rss;                /* final residual sum of squares            */
    int    rank;               /* numerical rank of the column-scaled J    */
    double cond;               /* 2-norm condition of the column-scaled J  */
} mft_cal_lsq_info;
/* cov_unscaled (np x np, may be NULL) receives pinv(J^T J); a free
 * parameter (nonzero step) that moves no residual gets an infinite
 * variance there (it is not identified, not exact). */
MFTDEF mft_result mft_cal_lsq(mft_cal_resid_fn resid, void *user, int np, int m, double *theta,
                       const double *step, int max_iter, double *cov_unscaled,
                       mft_cal_lsq_info *info, void *alloc_ctx);

/* Plug-in forward model (replaces the built-in CFT or MFT model): predict
 * the measured channel (u under force control, F under displacement
 * control) for the rows of one trial from the circular fold law, the specimen force
 * scale and the effect parameters. */
typedef int (*mft_cal_forward_fn)(void *user, const mft_cal_data *d, int trial,
                                  const mft_law *law, double force_scale,
                                  const double effect[MFT_CAL_P_COUNT], double *u_out);

/* MFT forward model (structure: mft data): the quasi-static MFT of the core
 * (sections 4-14, zero config plus n_modules, R, l, beta_deg and the two
 * laws), each solve starting from the previous state. The specimen force
 * scale a multiplies every fold force: u(F; a) = u(F/a; 1).
 * Force control (control 0): stepped along a measured force history F (any
 * sign of increment); an increment larger than max_dF is split; a snap is
 * resolved by the core's relaxation fallback (and, if that stalls, a longer
 * relaxation). Effects: compliance (u += C F) and sensor_offset (u += d0).
 * Displacement control (control 1): the input is the crosshead position x,
 * the output the force F; the tube's end displacement u is prescribed to the
 * core (MFT_CONTROL_DISP, the reaction as F) in increments of at most max_du
 * and solves u + C F(u) + d0 = x per row (secant on u), so a fold on its
 * negative-stiffness segment shows as a force drop, and compliance turns it
 * into a snap. The closed tube is rigid in compression: u never goes below
 * its rest position; a row that asks for less sits on the stop, with F =
 * (x - d0 - u_rest)/C, or without compliance any F <= 0 (the stop carries
 * whatever the machine pushes): F_meas[i] if F_meas is given and <= 0, else 0
 * (docs/CALIBRATION.md section 11).
 * Every other effect parameter must be 0 (MFT_ERR_UNSUPPORTED). */
typedef struct mft_cal_mft_model {
    int     n_modules;         /* N, 1..MFT_MAX_MODULES                     */
    double  R, l, beta_deg;    /* geometry; 0 -> core defaults (2, 3.6, 60) */
    mft_law circ, helic;       /* laws; nseg == 0 -> Table S1               */
    double  force_scale;       /* specimen factor a (0 means 1)             */
    double  effect[MFT_CAL_P_COUNT];
    double  max_dF;            /* largest force increment per solve [N] (0 -> 0.02) */
    double  tol_res;           /* Newton residual tolerance (0 -> 1e-9)     */
    int     control;           /* 0 = force (default), 1 = displacement     */
    double  max_du;            /* control 1: largest u increment per solve [mm] (0 -> 0.01) */
    const double *F_meas;      /* control 1: measured F (n) or NULL (the stop rows) */
} mft_cal_mft_model;
/* Simulate one trial from the reference state (F = 0, at rest): in (n) is F
 * under force control, x under displacement control; out (n) is u, resp. F.
 * Writes, if not NULL, ur (n, radial end displacement) and theta (n, end
 * slope). Returns MFT_OK or the code of a solve that failed (out is written
 * up to the row before it). */
MFTDEF mft_result mft_cal_mft_simulate(const mft_cal_mft_model *m, int n, const double *in, double *out,
                                double *ur, double *theta, void *alloc_ctx);

typedef struct mft_cal_opts {
    int      max_rounds;       /* effects added at most (0 -> 3)            */
    int      screen;           /* candidates refitted per round, best signature
                                  scores first (0 -> all 7)                 */
    int      max_iter;         /* LM iterations per fit (0 -> 20)           */
    double   min_gain;         /* unused (0 -> 0.05): kept for compatibility */
    int      bootstrap;        /* S10 bootstrap resamples (0 -> 200)        */
    unsigned seed;             /* bootstrap seed (0 -> 12345)               */
    mft_cal_forward_fn forward;/* NULL -> built-in CFT model                */
    void    *forward_user;
    void    *alloc_ctx;
    /* structure: mft without a forward function: the built-in MFT model
     * with these laws held fixed (calibrate them on CFT data first; nseg
     * == 0 -> Table S1); the loop then fits the specimen scales and the
     * effects that apply to an MFT (compliance, sensor_offset). */
    mft_law  mft_circ, mft_helic;
    double   mft_max_dF;       /* force increment per solve (0 -> 0.02 N)   */
    double   huber;            /* pseudo-Huber constant of the robust fits, in
                                  noise-floor SDs (0 -> 3): the answer should
                                  not depend on it (tests/test_calibration.c) */
} mft_cal_opts;
MFTDEF mft_cal_opts mft_cal_opts_default(void);
/* The values mft_cal_run will use for in (NULL = defaults): zero fields take
 * the defaults above; a negative or out-of-range field gives MFT_ERR_ARG and
 * msg (MFT_MSG_LEN bytes, may be NULL) names it. */
MFTDEF mft_result mft_cal_opts_resolve(const mft_cal_opts *in, mft_cal_opts *out, char *msg);

/* One model in the loop: the baseline or the model after an added effect. */
typedef struct mft_cal_stage {
    int    effect;             /* -1 baseline, else the effect added        */
    double rms, rms_sd;        /* held-out RMS [mm] and its spread over trials */
    double rss_train;          /* training residual sum of squares          */
    double bic;                /* information criterion with n_eff          */
    double z;                  /* added effect parameter / its SD           */
    double white_p;            /* held-out whiteness p-value (AR(1) removed) */
} mft_cal_stage;

/* effects that fit equally well, and the experiment that tells them apart */
typedef struct mft_cal_group {
    int  n;
    int  effect[MFT_CAL_EFFECT_COUNT];
    char experiment[320];
} mft_cal_group;

typedef struct mft_cal_report {
    /* S10: law from the median over specimens, bootstrap covariance */
    int     s10_ok;            /* 1 if the S10 fit ran                      */
    int     s10_trilinear;     /* 1 trilinear, 0 linear (no snap seen)      */
    mft_law s10_law;
    double  s10_p[5], s10_sd[5];   /* k1,k2,k3 [N/mm^2], l1,l2 [mm]         */
    double  s10_cov[25];       /* (5 x 5) covariance of s10_p               */
    int     s10_rank;          /* rank of s10_cov                           */
    double  s10_cond;          /* condition of the open-branch LSQ design   */
    double  s10_f1, s10_f2;    /* instability forces per length [N/mm]      */
    int     s10_f2_bound;      /* 1: contraction instability never reached,
                                  s10_f2 is only an upper bound            */
    int     s10_units;         /* specimens (or trials) the median runs over */
    /* loop */
    int     ntrain, ntest;     /* samples used for fitting / held out       */
    int     holdout_specimens; /* 1 whole specimens held out, 0 trials      */
    double  noise_floor;       /* estimated noise SD [mm]                   */
    double  noise_rho;         /* its lag-1 correlation                     */
    double  noise_declared;    /* from the file, < 0 if absent              */
    double  n_eff_ratio;       /* effective / actual sample size            */
    int     nstage;
    mft_cal_stage stage[MFT_CAL_EFFECT_COUNT + 1];
    int     n_added;           /* effects named: added and not tied         */
    int     effects_added[MFT_CAL_EFFECT_COUNT];
    int     n_model;           /* effects in the fitted model (a tie group is
                                  represented by its first member)          */
    int     model_effects[MFT_CAL_EFFECT_COUNT];
    int     ngroup;            /* tie groups (indistinguishable effects)    */
    mft_cal_group group[MFT_CAL_EFFECT_COUNT];
    int     control;           /* 0 force control, 1 displacement control   */
    char    rms_unit[4];       /* unit of every RMS and of the noise floor:
                                  "mm" (force control) or "N"               */
    int     nstart;            /* baseline starts that converged            */
    double  start_spread;      /* (max - min) / min of their held-out RMS   */
    double  spec_p[5], spec_sd[5]; /* k1,k2,k3,l1,l2: median, SD over specimens */
    double  spec_se[5];        /* SD of each spec_p from the fit covariance
                                  (delta method through the per-specimen
                                  laws): the uncertainty of the median of
                                  these specimens, not their spread        */
    int     spec_n;            /* specimens in that summary (0: none)       */
    int     n_open_snaps, n_close_snaps, n_spinodal; /* in the fitted model  */
    int     f2_bound;          /* 1: no fold closed again, f2 only bounded  */
    double  f2_bound_value;    /* f2 < this [N/mm]                          */
    int     n_unident;         /* law values the data do not fix            */
    char    not_identified[700];
    double  rms_before, rms_after, rms_before_sd, rms_after_sd;
    double  score[MFT_CAL_EFFECT_COUNT];     /* first-round signature score (0..1) */
    double  tried_rms[MFT_CAL_EFFECT_COUNT]; /* first-round held-out RMS if refitted, else -1 */
    int     applicable[MFT_CAL_EFFECT_COUNT];
    int     unexplained;       /* 1 if structure remains that nothing explains */
    /* the drift probe (outside the effect list): a trend b (t - t0) in the
     * measured channel from each trial's first sample, tested on the
     * final model's training residual (score test, CALIBRATION.md s. 4) */
    int     trend_found;       /* 1: significant and material: unexplained   */
    int     trend_won;         /* 1: it beat the best candidate of a round,
                                  which was then not added                 */
    int     trend_kind;        /* 0: in the measured channel (a sensor, or the
                                  load cell under displacement control);
                                  1: in the controlled input (the load cell
                                  under force control, the crosshead under
                                  displacement control)                    */
    double  trend_rate;        /* b [mm/s or N/s, the unit of that channel],
                                  per sample without t                     */
    double  trend_stat;        /* statistic (chi-squared, 1 dof, if none)    */
    double  trend_share;       /* variance it explains / noise floor^2       */
    char    verdict[400];
    char    indistinct[400];   /* "" or which effects cannot be told apart and how to separate them */
    /* final parameters */
    int     np;
    char    pname[MFT_CAL_MAX_PARAMS][24];
    double  pval[MFT_CAL_MAX_PARAMS], psd[MFT_CAL_MAX_PARAMS];
    int     pstate[MFT_CAL_MAX_PARAMS]; /* MFT_CAL_SD_*: what psd means; psd
                                  is NaN for every state but MFT_CAL_SD_OK  */
    int     rank;              /* of the final LM Jacobian                  */
    double  cond;
    mft_law law;               /* final law (population: mean specimen)     */
    double  effect[MFT_CAL_P_COUNT];   /* final effect parameters            */
    /* private: models for mft_cal_predict */
    int     nlaw_, np_before_, np_after_, use_before_[MFT_CAL_P_COUNT], use_after_[MFT_CAL_P_COUNT];
    double  theta_before_[MFT_CAL_MAX_PARAMS], theta_after_[MFT_CAL_MAX_PARAMS], dscale_[5];
    char    msg[320];      /* reason when mft_cal_run fails             */
    int     is_mft;            /* 1: MFT data compared with the built-in MFT model */
    mft_law mft_helic;         /* the helical law used (is_mft)             */
} mft_cal_report;

/* What the SD of a fitted parameter is (mft_cal_report.pstate). Only
 * MFT_CAL_SD_OK is a measurement; the others are not identified and their
 * psd is NaN (null in the JSON, with "sd_status"):
 *   HELD     the fit held the parameter fixed (a rate effect under force
 *            control moves the specimens' snap forces, not the population's)
 *   LOWER    the data bound it from below only: the snap force of a
 *            specimen (or their mean) whose trials end before the
 *            instability; pval is the least value they allow
 *   UPPER    the same from above (the closing snap force f2)
 *   UNFIXED  no residual of these data moves it */
enum { MFT_CAL_SD_OK = 0, MFT_CAL_SD_HELD, MFT_CAL_SD_LOWER, MFT_CAL_SD_UPPER, MFT_CAL_SD_UNFIXED };

/* S10 calibration and the residual loop on a CFT data set; on MFT data the
 * comparison with the MFT built from the given laws, and the loop on it. */
MFTDEF mft_result mft_cal_run(const mft_cal_data *d, const mft_cal_opts *opt, mft_cal_report *rep);
/* Model prediction of every sample (u, n) with the baseline (which = 0) or
 * the final model (which = 1); is_heldout (n, may be NULL) flags held-out rows. */
MFTDEF mft_result mft_cal_predict(const mft_cal_data *d, const mft_cal_report *rep,
                           const mft_cal_opts *opt, int which, double *u, int *is_heldout);
/* Text / JSON report into buf (cap bytes, NUL-terminated, may be NULL with
 * cap 0): returns the length needed, excluding the NUL. */
MFTDEF size_t mft_cal_report_text(const mft_cal_report *rep, const mft_cal_data *d, char *buf, size_t cap);
MFTDEF size_t mft_cal_report_json(const mft_cal_report *rep, char *buf, size_t cap);
#endif /* MFT_NO_CALIBRATION */

#ifdef __cplusplus
}
#endif
#endif /* MFT_H_INCLUDED */

/* ====================================================================== */
/* ========================== IMPLEMENTATION ============================ */
/* ====================================================================== */
/* MFT_NO_IMPLEMENTATION (public, USAGE above) wins over MFT_IMPLEMENTATION;
 * MFT__IMPLEMENTATION_DONE is the private include-once guard */
#if defined(MFT_IMPLEMENTATION) && !defined(MFT_NO_IMPLEMENTATION)
#ifndef MFT__IMPLEMENTATION_DONE
#define MFT__IMPLEMENTATION_DONE

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#if defined(MFT_MALLOC) != defined(MFT_FREE)
#error "mft.h: define both MFT_MALLOC and MFT_FREE, or neither"
#endif
#ifndef MFT_MALLOC
#include <stdlib.h>
#define MFT_MALLOC(sz, ctx) ((void)(ctx), malloc(sz))
#define MFT_FREE(p, ctx) ((void)(ctx), free(p))
#endif

#ifdef MFT_STATIC
#if defined(__GNUC__) || defined(__clang__)
#define MFT__DEF static __attribute__((unused)) /* a user need not call every function */
#else
#define MFT__DEF static
#endif
#else
#define MFT__DEF
#endif

#define MFT__PI 3.14159265358979323846

/* Relaxation trace (instrumentation, off by default): a program that
 * defines MFT_RELAX_TRACE(where, status, iterations) before the
 * implementation is told of every solver run of mft_newton (where "newton",
 * "relax" or "fallback": that run's status and iterations) and of the
 * outcome of every mft_relax_stable ("stable": the status of the relaxation
 * and its retry, before any perturbation, with their iterations;
 * "perturb": one perturbed relaxation of a saddle; "skip": iterations of
 * a limit cycle skipped, counted in the run's iterations but not done;
 * "cut": a run a stall test ended early). The macro runs in the
 * solver's thread. examples/reading_table.c --iterations uses it. */
#ifndef MFT_RELAX_TRACE
#define MFT_RELAX_TRACE(where, status, iterations) ((void)0)
#endif

static int mft__finite(double v) { return v == v && v - v == 0.0; }

/* 1 >>results */
MFT__DEF const char *mft_result_string(int code)
{
    switch (code) {
#define MFT__X(name, val, msg) case val: return #name ": " msg;
        MFT__RESULT_LIST(MFT__X)
#undef MFT__X
    default: return "unknown mft result code";
    }
}
MFT__DEF const char *mft_version(void) { return MFT_VERSION_STRING; }

/* The one error-text writer: formats a sentence naming the offending field
 * into msg (MFT_MSG_LEN bytes, may be NULL) and returns code. */
#if defined(__GNUC__) || defined(__clang__)
__attribute__((format(printf, 3, 4)))
#endif
static mft_result mft__fail(char *msg, int code, const char *fmt, ...)
{
    if (msg) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(msg, MFT_MSG_LEN, fmt, ap);
        va_end(ap);
    }
    return (mft_result)code;
}
/* value v is finite and in [lo, hi] */
static int mft__in(double v, double lo, double hi) { return v == v && v >= lo && v <= hi; }

/* The workspace pattern of every driver: the caller's work (its size from
 * the matching *_workspace_size query) or, when work is NULL, bytes from
 * MFT_MALLOC with the model's ctx; mft__ws_end frees only what was
 * allocated here. */
static void *mft__ws_begin(void *work, size_t bytes, void *ctx) { return work ? work : MFT_MALLOC(bytes, ctx); }
static void mft__ws_end(void *work, void *mem, void *ctx)
{
    if (!work && mem) MFT_FREE(mem, ctx);
    (void)ctx;
}
static size_t mft__align16(size_t b) { return (b + 15) / 16 * 16; }

/* A load: control 0/1 and finite, bounded values (|value| <= 1e12). */
static int mft__load_check(const mft_load *ld, const char *pre, char *msg)
{
    if (!ld) return MFT_OK;
    if (ld->control != MFT_CONTROL_FORCE && ld->control != MFT_CONTROL_DISP)
        return mft__fail(msg, MFT_ERR_ARG, "%scontrol = %d: must be MFT_CONTROL_FORCE or MFT_CONTROL_DISP", pre, ld->control);
    if (!mft__finite(ld->Fz) || !mft__finite(ld->Fs) || !mft__finite(ld->M) || !mft__finite(ld->uz))
        return mft__fail(msg, MFT_ERR_NONFINITE, "%sFz, Fs, M and uz must be finite", pre);
    if (!mft__in(ld->Fz, -1e12, 1e12) || !mft__in(ld->Fs, -1e12, 1e12) || !mft__in(ld->M, -1e12, 1e12) ||
        !mft__in(ld->uz, -1e12, 1e12))
        return mft__fail(msg, MFT_ERR_ARG, "%sFz, Fs, M and uz must have |value| <= 1e12", pre);
    return MFT_OK;
}

/* 2 >>laws */
MFT__DEF mft_result mft_law_init(mft_law *law, int nseg, const double *k_in, const double *brk_in)
{
    int j;
    double k[MFT_LAW_MAX_SEG], brk[MFT_LAW_MAX_SEG];
    if (!law || !k_in || nseg < 1 || nseg > MFT_LAW_MAX_SEG) return MFT_ERR_LAW;
    if (nseg > 1 && !brk_in) return MFT_ERR_LAW;
    /* copy first: k_in / brk_in may be law's own arrays */
    for (j = 0; j < nseg; ++j) k[j] = k_in[j];
    for (j = 0; j + 1 < nseg; ++j) brk[j] = brk_in[j];
    memset(law, 0, sizeof *law);
    law->nseg = nseg;
    for (j = 0; j < nseg; ++j) {
        if (!mft__finite(k[j])) return MFT_ERR_LAW;
        law->k[j] = k[j];
    }
    for (j = 0; j + 1 < nseg; ++j) {
        if (!mft__finite(brk[j]) || brk[j] <= 0.0) return MFT_ERR_LAW;
        if (j > 0 && brk[j] <= brk[j - 1]) return MFT_ERR_LAW;
        law->brk[j] = brk[j];
    }
    /* f and Psi at the breakpoints, integrating segment by segment from 0 */
    {
        double f = 0.0, p = 0.0, w = 0.0;
        for (j = 0; j + 1 < nseg; ++j) {
            double d = law->brk[j] - w;
            p += f * d + 0.5 * law->k[j] * d * d;
            f += law->k[j] * d;
            w = law->brk[j];
            law->fb[j] = f;
            law->pb[j] = p;
        }
    }
    return MFT_OK;
}

MFT__DEF mft_result mft_law_linear(mft_law *law, double k) { return mft_law_init(law, 1, &k, NULL); }

MFT__DEF mft_result mft_law_trilinear(mft_law *law, const double k[3], const double brk[2])
{
    return mft_law_init(law, 3, k, brk);
}

MFT__DEF mft_result mft_law_table_s1_circ(mft_law *law)
{
    static const double k[3] = {0.9, -0.2, 0.6}, b[2] = {0.2, 1.3};
    return mft_law_init(law, 3, k, b);
}

MFT__DEF mft_result mft_law_table_s1_helic(mft_law *law) { return mft_law_linear(law, 1.3); }

/* a law usable by the evaluators: nseg in 1..MFT_LAW_MAX_SEG */
static int mft__law_usable(const mft_law *law) { return law && law->nseg >= 1 && law->nseg <= MFT_LAW_MAX_SEG; }

MFT__DEF int mft_law_segment(const mft_law *law, double w)
{
    int j = 0;
    if (!mft__law_usable(law)) return MFT_ERR_ARG;
    while (j + 1 < law->nseg && w >= law->brk[j]) ++j;
    return j;
}

MFT__DEF double mft_law_force(const mft_law *law, double w)
{
    int j = mft_law_segment(law, w);
    if (j < 0) return 0.0 * HUGE_VAL; /* NaN: NULL or uninitialised law */
    if (j == 0) return law->k[0] * w;
    return law->fb[j - 1] + law->k[j] * (w - law->brk[j - 1]);
}

MFT__DEF double mft_law_energy(const mft_law *law, double w)
{
    int j = mft_law_segment(law, w);
    double d;
    if (j < 0) return 0.0 * HUGE_VAL; /* NaN: NULL or uninitialised law */
    if (j == 0) return 0.5 * law->k[0] * w * w;
    d = w - law->brk[j - 1];
    return law->pb[j - 1] + law->fb[j - 1] * d + 0.5 * law->k[j] * d * d;
}

MFT__DEF double mft_law_stiffness(const mft_law *law, double w)
{
    int j = mft_law_segment(law, w);
    if (j < 0) return 0.0 * HUGE_VAL; /* NaN: NULL or uninitialised law */
    return law->k[j];
}

MFT__DEF int mft_law_stable_phases(const mft_law *law, double *w_out, int max)
{
    int j, n = 0;
    if (!mft__law_usable(law) || max < 0) return MFT_ERR_ARG;
    for (j = 0; j < law->nseg; ++j) {
        double w0 = j == 0 ? 0.0 : law->brk[j - 1];
        double f0 = j == 0 ? 0.0 : law->fb[j - 1];
        double w1 = j + 1 < law->nseg ? law->brk[j] : HUGE_VAL;
        double ws;
        if (law->k[j] <= 0.0) continue;
        if (j == 0) ws = 0.0;
        else ws = w0 - f0 / law->k[j];
        if (ws < w0 || ws >= w1) continue;
        if (n < max && w_out) w_out[n] = ws;
        ++n;
    }
    return n;
}

MFT__DEF mft_result mft_law_check_bistable(const mft_law *law)
{
    double w[MFT_LAW_MAX_SEG];
    int n = mft_law_stable_phases(law, w, MFT_LAW_MAX_SEG), i;
    for (i = 0; i < n; ++i)
        if (w[i] > 0.0) return MFT_OK;
    return MFT_ERR_LAW_UNSTABLE;
}

/* Spinodal interval [lo, hi): from the first to past the last negative slope. */
static int mft__law_spinodal(const mft_law *law, double *lo, double *hi)
{
    int j, first = -1, last = -1;
    for (j = 0; j < law->nseg; ++j)
        if (law->k[j] < 0.0) { if (first < 0) first = j; last = j; }
    if (first < 0 || first == 0 || last == law->nseg - 1) return 0;
    *lo = law->brk[first - 1];
    *hi = law->brk[last];
    return 1;
}

MFT__DEF int mft_law_phase(const mft_law *law, double w)
{
    double lo, hi;
    if (!mft__law_usable(law)) return MFT_ERR_ARG;
    if (!mft__law_spinodal(law, &lo, &hi)) return 0;
    return w < lo ? 0 : (w < hi ? 1 : 2);
}

/* 3 >>strips
 * On a sub-interval t in [t0,t1] of the strip parameter (x = L t) where w(t)
 * stays in one segment, Psi(w(t)) is quadratic in t, f(w(t)) t is quadratic,
 * f'(w) t^2 is quadratic: Simpson's rule is exact. Sub-intervals are cut at
 * the breakpoint crossings t_b = (b - wa)/(wb - wa), computed only for a
 * breakpoint strictly between wa and wb (so the division is safe). */
static void mft__strip_piece(const mft_law *law, double wa, double wb, double t0, double t1,
                             double acc[6])
{
    double tm = 0.5 * (t0 + t1), dt = t1 - t0, ts[3], wts[3] = {1.0, 4.0, 1.0};
    int i, seg;
    double km;
    ts[0] = t0; ts[1] = tm; ts[2] = t1;
    seg = mft_law_segment(law, wa + tm * (wb - wa));
    km = law->k[seg];
    for (i = 0; i < 3; ++i) {
        double t = ts[i], w = wa + t * (wb - wa), s = 1.0 - t, p, f, c = wts[i] * dt / 6.0;
        /* evaluate on the segment of the midpoint (exact polynomial extension) */
        if (seg == 0) { p = 0.5 * law->k[0] * w * w; f = law->k[0] * w; }
        else {
            double d = w - law->brk[seg - 1];
            p = law->pb[seg - 1] + law->fb[seg - 1] * d + 0.5 * km * d * d;
            f = law->fb[seg - 1] + km * d;
        }
        acc[0] += c * p;
        acc[1] += c * f * s;
        acc[2] += c * f * t;
        acc[3] += c * km * s * s;
        acc[4] += c * km * s * t;
        acc[5] += c * km * t * t;
    }
}

MFT__DEF double mft_strip_energy(const mft_law *law, double L, double wa, double wb,
                                 double g[2], double h[3])
{
    double acc[6] = {0, 0, 0, 0, 0, 0}, cuts[MFT_LAW_MAX_SEG + 2], lo = wa < wb ? wa : wb,
           hi = wa < wb ? wb : wa;
    int nc = 0, j;
    if (!mft__law_usable(law)) return 0.0 * HUGE_VAL; /* NaN: NULL or uninitialised law */
    cuts[nc++] = 0.0;
    for (j = 0; j + 1 < law->nseg; ++j) {
        double b = law->brk[wa < wb ? j : law->nseg - 2 - j];
        if (b > lo && b < hi) {
            double t = (b - wa) / (wb - wa);
            if (t > cuts[nc - 1] && t < 1.0) cuts[nc++] = t;
        }
    }
    cuts[nc++] = 1.0;
    for (j = 0; j + 1 < nc; ++j) mft__strip_piece(law, wa, wb, cuts[j], cuts[j + 1], acc);
    if (g) { g[0] = L * acc[1]; g[1] = L * acc[2]; }
    if (h) { h[0] = L * acc[3]; h[1] = L * acc[4]; h[2] = L * acc[5]; }
    return L * acc[0];
}

MFT__DEF mft_result mft_strip_phase_fractions(const mft_law *law, double wa, double wb, double frac[3])
{
    double lo, hi, w0 = wa < wb ? wa : wb, w1 = wa < wb ? wb : wa, span = w1 - w0;
    if (!frac) return MFT_ERR_ARG;
    frac[0] = frac[1] = frac[2] = 0.0;
    if (!mft__law_usable(law) || !mft__finite(wa) || !mft__finite(wb)) { frac[0] = frac[1] = frac[2] = 0.0 * HUGE_VAL; return MFT_ERR_ARG; }
    if (!mft__law_spinodal(law, &lo, &hi)) { frac[0] = 1.0; return MFT_OK; }
    if (span <= 0.0) { frac[mft_law_phase(law, w0)] = 1.0; return MFT_OK; }
    {
        double a = (lo < w0 ? w0 : (lo > w1 ? w1 : lo)), b = (hi < w0 ? w0 : (hi > w1 ? w1 : hi));
        frac[0] = (a - w0) / span;
        frac[1] = (b - a) / span;
        frac[2] = (w1 - b) / span;
    }
    return MFT_OK;
}

/* 4 >>model */
#define MFT__STR_(x) #x
#define MFT__XSTR(x) MFT__STR_(x)
#define MFT__IU(m) (3 * (m))
#define MFT__IP1(m) (3 * (m) + 1)
#define MFT__IP2(m) (3 * (m) + 2)
#define MFT__IG(M, j) (3 * (M)->N + (j))

static void mft__msg(char *msg, size_t len, const char *text)
{
    size_t i;
    if (!msg || len == 0) return;
    for (i = 0; i + 1 < len && text[i]; ++i) msg[i] = text[i];
    msg[i] = 0;
}

MFT__DEF mft_config mft_config_default(void)
{
    mft_config c;
    memset(&c, 0, sizeof c);
    return c;
}

static int mft__law_ok(const mft_law *L)
{
    int j;
    if (L->nseg < 1 || L->nseg > MFT_LAW_MAX_SEG) return 0;
    for (j = 0; j < L->nseg; ++j) if (!mft__finite(L->k[j])) return 0;
    for (j = 0; j + 1 < L->nseg; ++j)
        if (!mft__finite(L->brk[j]) || L->brk[j] <= 0.0 || (j && L->brk[j] <= L->brk[j - 1])) return 0;
    return 1;
}

static void mft__end_ref_compute(const mft_model *M, double P0[2]);

MFT__DEF mft_result mft_model_init(mft_model *M, const mft_config *cfg, char *msg, size_t msg_len)
{
    mft_config c;
    mft_law hd, cd;
    int m;
    if (!M) { mft__msg(msg, msg_len, "model is NULL"); return MFT_ERR_ARG; }
    memset(M, 0, sizeof *M);
    if (cfg) c = *cfg; else c = mft_config_default();
    if (c.n_modules == 0) c.n_modules = 6;
    if (c.R == 0.0) c.R = 2.0;
    if (c.l == 0.0) c.l = 3.6;
    if (c.beta_deg == 0.0) c.beta_deg = 60.0;
    if (c.H_factor == 0.0) c.H_factor = 2.0;
    if (c.eps == 0.0) c.eps = 1e-4;
    if (c.end_s == 0.0) c.end_s = 0.5;
    if (!mft__finite(c.R) || !mft__finite(c.l) || !mft__finite(c.beta_deg) || !mft__finite(c.H) ||
        !mft__finite(c.H_factor) || !mft__finite(c.eps) || !mft__finite(c.end_s)) {
        mft__msg(msg, msg_len, "config: R, l, beta_deg, H, H_factor, eps and end_s must be finite");
        return MFT_ERR_NONFINITE;
    }
    if (c.n_modules < 1 || c.n_modules > MFT_MAX_MODULES) {
        mft__msg(msg, msg_len, "config.n_modules must be in 1..MFT_MAX_MODULES (" MFT__XSTR(MFT_MAX_MODULES) ")");
        return MFT_ERR_ARG;
    }
    if (c.R <= 0.0 || c.l <= 0.0) { mft__msg(msg, msg_len, "config.R and config.l must be > 0"); return MFT_ERR_GEOMETRY; }
    if (!(c.beta_deg > 0.0 && c.beta_deg < 90.0)) {
        mft__msg(msg, msg_len, "config.beta_deg must lie strictly between 0 and 90 degrees");
        return MFT_ERR_GEOMETRY;
    }
    if (c.H < 0.0 || c.H_factor < 0.0) {
        mft__msg(msg, msg_len, c.H < 0.0 ? "config.H must be >= 0 (0 = H_factor*pi*R)" : "config.H_factor must be >= 0");
        return MFT_ERR_GEOMETRY;
    }
    if (c.R < 1e-6 || c.R > 1e6 || c.l < 1e-6 || c.l > 1e6 || c.H > 1e6 || c.H_factor > 1e6) {
        mft__msg(msg, msg_len, "config: R and l must lie in [1e-6, 1e6] mm, H and H_factor at most 1e6");
        return MFT_ERR_GEOMETRY;
    }
    if (c.eps < 0.0 || c.eps > 1.0) { mft__msg(msg, msg_len, "config.eps must lie in [0, 1] (0 = 1e-4)"); return MFT_ERR_ARG; }
    if (c.end_s < 0.0 || c.end_s > 1.0) { mft__msg(msg, msg_len, "config.end_s must lie in [0, 1]"); return MFT_ERR_ARG; }
    if (c.contact_de < 0 || c.contact_de > MFT_CONTACT_DE_ON) {
        mft__msg(msg, msg_len, "config.contact_de must be MFT_CONTACT_DE_DEFAULT, _OFF or _ON");
        return MFT_ERR_ARG;
    }
    if (c.kinematics < 0 || c.kinematics >= MFT_KIN_COUNT_) {
        mft__msg(msg, msg_len, "config.kinematics must be MFT_KIN_DEFAULT, _LITERAL or _FREE_ENDS");
        return MFT_ERR_ARG;
    }
    if (c.chain < 0 || c.chain >= MFT_CHAIN_COUNT_) {
        mft__msg(msg, msg_len, "config.chain must be MFT_CHAIN_DEFAULT, _CLAMPED or _LITERAL");
        return MFT_ERR_ARG;
    }
    if (c.connector_form < 0 || c.connector_form >= MFT_CONFORM_COUNT_) {
        mft__msg(msg, msg_len, "config.connector_form must be MFT_CONFORM_DEFAULT, _FACES or _EQ15");
        return MFT_ERR_ARG;
    }
    M->N = c.n_modules;
    M->chain = c.chain == MFT_CHAIN_LITERAL ? MFT_CHAIN_LITERAL : MFT_CHAIN_CLAMPED;
    M->conform = c.connector_form == MFT_CONFORM_EQ15 ? MFT_CONFORM_EQ15 : MFT_CONFORM_FACES;
    M->alloc_ctx = c.alloc_ctx;
    M->kin = c.kinematics == MFT_KIN_FREE_ENDS ? MFT_KIN_FREE_ENDS : MFT_KIN_LITERAL;
    M->contact_de = c.contact_de == MFT_CONTACT_DE_ON ||
                    (c.contact_de == MFT_CONTACT_DE_DEFAULT && M->kin == MFT_KIN_FREE_ENDS);
    M->R = c.R; M->l = c.l;
    M->beta = c.beta_deg * MFT__PI / 180.0;
    M->cb = cos(M->beta); M->sb = sin(M->beta);
    M->H = c.H > 0.0 ? c.H : c.H_factor * MFT__PI * c.R;
    M->H2 = c.l * tan(M->beta);
    M->H1 = M->H - M->H2;
    M->a = c.l / M->cb;
    M->eps = c.eps;
    M->end_s = c.end_s * M->H;
    if (!(M->H2 > 0.0 && M->H1 > 0.0)) {
        mft__msg(msg, msg_len, "geometry: H2 = l*tan(beta) must be < H (raise H or H_factor, or lower beta_deg or l)");
        return MFT_ERR_GEOMETRY;
    }
    hd = c.helic_default; cd = c.circ_default;
    if (hd.nseg == 0) mft_law_table_s1_helic(&hd);
    else if (!mft__law_ok(&c.helic_default) ||
             mft_law_init(&hd, c.helic_default.nseg, c.helic_default.k, c.helic_default.brk) != MFT_OK) {
        mft__msg(msg, msg_len, "config.helic_default: invalid law (segments 1..8, breakpoints > 0 increasing, finite)");
        return MFT_ERR_LAW;
    }
    if (cd.nseg == 0) mft_law_table_s1_circ(&cd);
    else if (!mft__law_ok(&c.circ_default) ||
             mft_law_init(&cd, c.circ_default.nseg, c.circ_default.k, c.circ_default.brk) != MFT_OK) {
        mft__msg(msg, msg_len, "config.circ_default: invalid law (segments 1..8, breakpoints > 0 increasing, finite)");
        return MFT_ERR_LAW;
    }
    for (m = 0; m < M->N; ++m) {
        int h = c.hand[m];
        if (h != MFT_HAND_DEFAULT && h != MFT_HAND_STANDARD && h != MFT_HAND_MIRRORED && h != MFT_HAND_MIRRORED_Z) {
            mft__msg(msg, msg_len, "config.hand[m] must be MFT_HAND_DEFAULT, _STANDARD, _MIRRORED or _MIRRORED_Z");
            return MFT_ERR_ARG;
        }
        M->sig[m] = (h == MFT_HAND_MIRRORED || h == MFT_HAND_MIRRORED_Z) ? -1 : 1;
        M->mir[m] = h == MFT_HAND_MIRRORED ? 1 : (h == MFT_HAND_MIRRORED_Z ? 2 : 0);
        if (c.helic[m].nseg == 0) M->helic[m] = hd;
        else if (!mft__law_ok(&c.helic[m]) ||
                 mft_law_init(&M->helic[m], c.helic[m].nseg, c.helic[m].k, c.helic[m].brk) != MFT_OK) {
            mft__msg(msg, msg_len, "config.helic[m]: invalid law (segments 1..8, breakpoints > 0 increasing, finite)");
            return MFT_ERR_LAW;
        }
        if (m + 1 < M->N) {
            int t = c.connector[m];
            if (t != MFT_CON_DEFAULT && t != MFT_CON_SPC && t != MFT_CON_TPC) {
                mft__msg(msg, msg_len, "config.connector[j] must be MFT_CON_DEFAULT, _SPC or _TPC");
                return MFT_ERR_ARG;
            }
            M->con[m] = t == MFT_CON_DEFAULT ? (m % 2 == 0 ? MFT_CON_SPC : MFT_CON_TPC) : t;
            if (c.circ[m].nseg == 0) M->circ[m] = cd;
            else if (!mft__law_ok(&c.circ[m]) ||
                     mft_law_init(&M->circ[m], c.circ[m].nseg, c.circ[m].k, c.circ[m].brk) != MFT_OK) {
                mft__msg(msg, msg_len, "config.circ[j]: invalid law (segments 1..8, breakpoints > 0 increasing, finite)");
                return MFT_ERR_LAW;
            }
        }
    }
    M->nq = 4 * M->N - 1;
    M->nmu = 2 * M->N;
    M->nlam = 3 * M->N - 1;
    /* reference nodes, standard module (S5.A) */
    M->node0[MFT_NODE_A][0] = 0.0;  M->node0[MFT_NODE_A][1] = 0.0;
    M->node0[MFT_NODE_B][0] = M->l; M->node0[MFT_NODE_B][1] = 0.0;
    M->node0[MFT_NODE_C][0] = M->l; M->node0[MFT_NODE_C][1] = M->H;
    M->node0[MFT_NODE_D][0] = 0.0;  M->node0[MFT_NODE_D][1] = M->H1;
    M->node0[MFT_NODE_E][0] = 0.0;  M->node0[MFT_NODE_E][1] = M->H1;
    M->node0[MFT_NODE_F][0] = M->l; M->node0[MFT_NODE_F][1] = M->H;
    M->node0[MFT_NODE_G][0] = 0.0;  M->node0[MFT_NODE_G][1] = M->H;
    mft__end_ref_compute(M, M->end0);
    mft__msg(msg, msg_len, "ok");
    return MFT_OK;
}

MFT__DEF int mft_model_nx(const mft_model *M, int control)
{
    if (!M || M->N < 1 || M->N > MFT_MAX_MODULES || (control != MFT_CONTROL_FORCE && control != MFT_CONTROL_DISP))
        return MFT_ERR_ARG;
    return M->nq + M->nmu + M->nlam + (control == MFT_CONTROL_DISP ? 1 : 0);
}

MFT__DEF double mft_model_fold_length(const mft_model *M) { return M ? M->H : 0.0; }

/* 5 >>module
 * A scalar s(q) with its derivatives over at most MFT__SC_MAX coordinates. */
#define MFT__SC_MAX 6
typedef struct mft__sc {
    double v;
    int    n;
    int    idx[MFT__SC_MAX];
    double g[MFT__SC_MAX];
    double h[MFT__SC_MAX][MFT__SC_MAX];
} mft__sc;

/* Only the entries of the n coordinates in use are ever read: a zero scalar
 * is v = 0, n = 0, and mft__sc_var zeroes the gradient entry and the Hessian
 * row and column of a coordinate when it enters (no memset of the whole
 * struct; the same numbers). */
static void mft__sc_zero(mft__sc *s) { s->v = 0.0; s->n = 0; }
static int mft__sc_var(mft__sc *s, int gi)
{
    int i, n = s->n;
    for (i = 0; i < n; ++i) if (s->idx[i] == gi) return i;
    s->idx[n] = gi;
    s->g[n] = 0.0;
    for (i = 0; i <= n; ++i) s->h[n][i] = s->h[i][n] = 0.0;
    return s->n++;
}

/* T(alpha) = (R(alpha) p) . n and its first two derivatives in alpha. */
/* t[0] is ((R(alpha) - I) p) . n, computed with cos(alpha) - 1 = -2 sin^2(alpha/2)
 * so that the second-order opening of a wedge (w0 ~ u^2, docs/MODEL.md §2) is
 * not lost to cancellation; t[1], t[2] are d/dalpha and d2/dalpha2. */
/* tr = cos al, sin al, sin(al/2): the trigonometry of mft__rot_dot_t, made
 * once where one angle enters several terms */
static void mft__rot_trig(double al, double tr[3]) { tr[0] = cos(al); tr[1] = sin(al); tr[2] = sin(0.5 * al); }
static void mft__rot_dot_t(const double tr[3], const double p[2], const double n[2], double t[3])
{
    double c = tr[0], s = tr[1], h = tr[2], cm1 = -2.0 * h * h;
    double dz = cm1 * p[0] - s * p[1], ds = s * p[0] + cm1 * p[1];
    double rz = c * p[0] - s * p[1], rs = s * p[0] + c * p[1];
    t[0] = dz * n[0] + ds * n[1];
    t[1] = -rs * n[0] + rz * n[1];
    t[2] = -(rz * n[0] + rs * n[1]);
}

/* Add c * T(sig*phi) (variable gi, tr = mft__rot_trig(sig*phi)) into s. */
static void mft__sc_add_rot_t(mft__sc *s, int gi, const double tr[3], int sig, const double p[2],
                              const double n[2], double c)
{
    double t[3];
    int k = mft__sc_var(s, gi);
    mft__rot_dot_t(tr, p, n, t);
    s->v += c * t[0];
    s->g[k] += c * sig * t[1];
    s->h[k][k] += c * t[2];
}
static void mft__sc_add_rot(mft__sc *s, int gi, double phi, int sig, const double p[2],
                            const double n[2], double c)
{
    double tr[3];
    mft__rot_trig(sig * phi, tr);
    mft__sc_add_rot_t(s, gi, tr, sig, p, n, c);
}

/* w0 (which = 0) or wa (which = 1) of module m, opening positive:
 * w = (r_elem2 - r_elem1) . n_sp, n_sp = [-sin b, cos b] in the module's own
 * (standard) frame; the SI's Eq. 10 difference reversed (docs/MODEL.md). */
/* tr1, tr2: mft__rot_trig of sig*phi1, sig*phi2 (mft__module_w2 makes them
 * once for both elongations of the module) */
static void mft__module_w_t(const mft_model *M, int m, int which, const double tr1[3], const double tr2[3],
                            mft__sc *s)
{
    double n[2], p1[2], p2[2];
    int sg = M->sig[m];
    n[0] = -M->sb; n[1] = M->cb;
    mft__sc_zero(s);
    if (which == 0) { p2[0] = 0.0; p2[1] = -M->H2; p1[0] = 0.0; p1[1] = M->H1; }
    else { p2[0] = M->l; p2[1] = 0.0; p1[0] = M->l; p1[1] = M->H; }
    /* w = ((R2 - I) p2 - (R1 - I) p1) . n_sp: the reference part
     * (p2 + [0,H] - p1) . n_sp vanishes because D = E and C = F at q = 0 */
    s->v = 0.0;
    mft__sc_add_rot_t(s, MFT__IP2(m), tr2, sg, p2, n, 1.0);
    mft__sc_add_rot_t(s, MFT__IP1(m), tr1, sg, p1, n, -1.0);
}
static void mft__module_w(const mft_model *M, const double *q, int m, int which, mft__sc *s)
{
    double tr1[3], tr2[3];
    mft__rot_trig(M->sig[m] * q[MFT__IP1(m)], tr1);
    mft__rot_trig(M->sig[m] * q[MFT__IP2(m)], tr2);
    mft__module_w_t(M, m, which, tr1, tr2, s);
}
/* w[0] = w0, w[1] = wa of module m */
static void mft__module_w2(const mft_model *M, const double *q, int m, mft__sc w[2])
{
    double tr1[3], tr2[3];
    mft__rot_trig(M->sig[m] * q[MFT__IP1(m)], tr1);
    mft__rot_trig(M->sig[m] * q[MFT__IP2(m)], tr2);
    mft__module_w_t(M, m, 0, tr1, tr2, &w[0]);
    mft__module_w_t(M, m, 1, tr1, tr2, &w[1]);
}

/* g_C (which = 0) or g_F (which = 1), Eq. 18. */
static void mft__module_g(const mft_model *M, const double *q, int m, int which, mft__sc *s)
{
    double nc[2], p[2];
    int sg = M->sig[m], k;
    nc[0] = M->cb; nc[1] = M->sb;
    mft__sc_zero(s);
    if (M->kin == MFT_KIN_FREE_ENDS) {
        /* g_C slot pins the gauge u = 0; g_F slot is empty (its multiplier is 0) */
        if (which == 0) { k = mft__sc_var(s, MFT__IU(m)); s->v = q[MFT__IU(m)]; s->g[k] = 1.0; }
        return;
    }
    /* g = ((R - I) p) . n_c + u cos(beta), p = C - pivot (exact reference part 0) */
    if (which == 0) { p[0] = M->l; p[1] = M->H; mft__sc_add_rot(s, MFT__IP1(m), q[MFT__IP1(m)], sg, p, nc, 1.0); }
    else { p[0] = M->l; p[1] = 0.0; mft__sc_add_rot(s, MFT__IP2(m), q[MFT__IP2(m)], sg, p, nc, 1.0); }
    k = mft__sc_var(s, MFT__IU(m));
    s->v += q[MFT__IU(m)] * M->cb;
    s->g[k] += M->cb;
}

/* guard of the void kinematics evaluators: NULL or out-of-range arguments
 * leave NaN in the outputs (they have no return code) */
static int mft__kin_bad(const mft_model *M, const double *q, int idx, int lim)
{
    return !M || !q || M->N < 1 || M->N > MFT_MAX_MODULES || idx < 0 || idx >= lim;
}

MFT__DEF mft_result mft_module_elongations(const mft_model *M, const double *q, int m, double w[2])
{
    mft__sc s;
    if (!w) return MFT_ERR_ARG;
    if (mft__kin_bad(M, q, m, M ? M->N : 0)) { w[0] = w[1] = 0.0 * HUGE_VAL; return MFT_ERR_ARG; }
    mft__module_w(M, q, m, 0, &s); w[0] = s.v;
    mft__module_w(M, q, m, 1, &s); w[1] = s.v;
    return MFT_OK;
}

MFT__DEF mft_result mft_module_constraints(const mft_model *M, const double *q, int m, double g[2])
{
    mft__sc s;
    if (!g) return MFT_ERR_ARG;
    if (mft__kin_bad(M, q, m, M ? M->N : 0)) { g[0] = g[1] = 0.0 * HUGE_VAL; return MFT_ERR_ARG; }
    mft__module_g(M, q, m, 0, &s); g[0] = s.v;
    mft__module_g(M, q, m, 1, &s); g[1] = s.v;
    return MFT_OK;
}

/* 6 >>connector
 * The angle a connector sees is the geometric rotation of the face it meets:
 * -phi for a module mirrored in s (its face runs the other way), +phi else. */
static int mft__csig(const mft_model *M, int m) { return M->mir[m] == 1 ? -1 : 1; }

/* dst's slots of src's coordinates (entered into dst in src's order) */
static void mft__sc_map(mft__sc *dst, const mft__sc *src, int *a)
{
    int i;
    for (i = 0; i < src->n; ++i) a[i] = mft__sc_var(dst, src->idx[i]);
}
/* dst += c * src, derivatives only (the value is the caller's); dst != src. */
static void mft__sc_axpy(mft__sc *dst, const mft__sc *src, double c)
{
    int i, k, a[MFT__SC_MAX], n = src->n;
    mft__sc_map(dst, src, a);
    for (i = 0; i < n; ++i) {
        dst->g[a[i]] += c * src->g[i];
        for (k = 0; k < n; ++k) dst->h[a[i]][a[k]] += c * src->h[i][k];
    }
}

/* A small algebra on mft__sc (value, gradient, Hessian) so that the face
 * gaps below are written as formulas: constants, coordinates, sums, products
 * and tan / sin / cos of a scalar (chain rule). */
static void mft__sc_coord(mft__sc *s, const double *q, int gi, double c)
{
    mft__sc_zero(s);
    s->g[mft__sc_var(s, gi)] = c;
    s->v = c * q[gi];
}
static void mft__sc_add(mft__sc *dst, const mft__sc *src, double c) { dst->v += c * src->v; mft__sc_axpy(dst, src, c); }
/* s = f(a) by the chain rule, f0..f2 = f, f', f'' at a->v (s may be a: the
 * Hessian is made before the gradient it reads is overwritten) */
static void mft__sc_fn(mft__sc *s, const mft__sc *a, double f0, double f1, double f2)
{
    int i, k, n = a->n;
    if (s != a) { s->n = n; for (i = 0; i < n; ++i) s->idx[i] = a->idx[i]; }
    for (i = 0; i < n; ++i)
        for (k = 0; k < n; ++k) s->h[i][k] = f1 * a->h[i][k] + f2 * a->g[i] * a->g[k];
    for (i = 0; i < n; ++i) s->g[i] = f1 * a->g[i];
    s->v = f0;
}
static void mft__sc_tan(mft__sc *s, const mft__sc *a)
{
    double t = tan(a->v), d = 1.0 + t * t;
    mft__sc_fn(s, a, t, d, 2.0 * d * t);
}
static void mft__sc_sin(mft__sc *s, const mft__sc *a) { mft__sc_fn(s, a, sin(a->v), cos(a->v), -sin(a->v)); }
static void mft__sc_cos(mft__sc *s, const mft__sc *a) { mft__sc_fn(s, a, cos(a->v), -sin(a->v), -cos(a->v)); }
static void mft__sc_mul(mft__sc *s, const mft__sc *a, const mft__sc *b)
{
    mft__sc r;
    int i, k, ia[MFT__SC_MAX], ib[MFT__SC_MAX];
    mft__sc_zero(&r);
    r.v = a->v * b->v;
    mft__sc_axpy(&r, a, b->v);
    mft__sc_axpy(&r, b, a->v);
    mft__sc_map(&r, a, ia); /* a's and b's coordinates are in r already */
    mft__sc_map(&r, b, ib);
    for (i = 0; i < a->n; ++i)
        for (k = 0; k < b->n; ++k) {
            r.h[ia[i]][ib[k]] += a->g[i] * b->g[k];
            r.h[ib[k]][ia[i]] += a->g[i] * b->g[k];
        }
    *s = r;
}

/* Which faces meet at interface j (MFT_CONFORM_FACES, docs/MODEL.md §4): the
 * upstream module's downstream face is split (H1 | H2, both pivots on it)
 * only when it is mirrored in z; the downstream module's upstream face is
 * split unless it is mirrored in z. */
static int mft__face_split(const mft_model *M, int m, int up) { return up ? M->mir[m] == 2 : M->mir[m] != 2; }
static int mft__faces_form(const mft_model *M, int j)
{
    return M->conform == MFT_CONFORM_FACES && M->mir[j] != 1 && M->mir[j + 1] != 1;
}

/* Axial profile Z of module m's face at height h (piece 0: 0..H1, 1: H1..H)
 * in the connector's frame, measured from the connector's anchor point (the
 * face point the chain places at gap gamma: b upstream, c downstream, §5).
 * th = rotation of the connector frame against module m's frame (phi1 of the
 * upstream module for an SPC, 0 else). A whole face, and piece 0 of a split
 * face, is the line through the anchor with tilt phi1 - th: Z = -h tan(phi1 -
 * th). Piece 1 of a split face is the line through pivot G, a height H above
 * the anchor in m's frame, at (H sin th, H cos th) in the connector frame,
 * with tilt phi2 - th: Z = H sin th + (H cos th - h) tan(phi2 - th).
 * mft__face_line_of makes the line of one face piece once for every height
 * it is needed at (t = tan(phi - th); for piece 1 of a split face also
 * sin th, cos th), mft__face_line_z its Z at height h. */
typedef struct mft__face_line {
    int    second;      /* 1: piece 1 of a split face (the line through G) */
    mft__sc t, sn, cs;  /* sn, cs: only when second                        */
} mft__face_line;
static void mft__face_line_of(const mft_model *M, const double *q, int m, int up, int piece, const mft__sc *th,
                              mft__face_line *f)
{
    mft__sc a;
    f->second = piece == 1 && mft__face_split(M, m, up);
    mft__sc_coord(&a, q, f->second ? MFT__IP2(m) : MFT__IP1(m), 1.0);
    mft__sc_add(&a, th, -1.0);
    mft__sc_tan(&f->t, &a);
    if (!f->second) return;
    mft__sc_sin(&f->sn, th);
    mft__sc_cos(&f->cs, th);
}
/* Z of that line at height h */
static void mft__face_line_z(const mft_model *M, const mft__face_line *f, double h, mft__sc *Z)
{
    mft__sc a;
    mft__sc_zero(Z);
    if (!f->second) { mft__sc_add(Z, &f->t, -h); return; }
    mft__sc_zero(&a);
    mft__sc_add(&a, &f->cs, M->H);
    a.v -= h;
    mft__sc_mul(Z, &a, &f->t);
    mft__sc_add(Z, &f->sn, M->H);
}

/* The two face lines that meet at connector j on piece p: lk of the
 * upstream module's downstream face (in the connector frame, th = phi1 of
 * module j for an SPC), ln of the downstream module's upstream face. */
static void mft__face_lines(const mft_model *M, const double *q, int j, int piece, mft__face_line *lk,
                            mft__face_line *ln)
{
    mft__sc th;
    if (M->con[j] == MFT_CON_SPC) mft__sc_coord(&th, q, MFT__IP1(j), 1.0);
    else mft__sc_zero(&th);
    mft__face_line_of(M, q, j, 1, piece, &th, lk);
    mft__sc_zero(&th);
    mft__face_line_of(M, q, j + 1, 0, piece, &th, ln);
}

/* Gap of connector j at height h between the lines lk, ln of one piece:
 * gamma + Z_n - Z_k. */
static void mft__face_gap(const mft_model *M, const double *q, int j, const mft__face_line *lk,
                          const mft__face_line *ln, double h, mft__sc *w)
{
    mft__sc Z;
    mft__sc_coord(w, q, MFT__IG(M, j), 1.0);
    mft__face_line_z(M, lk, h, &Z);
    mft__sc_add(w, &Z, -1.0);
    mft__face_line_z(M, ln, h, &Z);
    mft__sc_add(w, &Z, 1.0);
}

/* MFT_CONFORM_FACES pairs: whole | whole -> one pair over 0..H (Eq. 15's
 * SPC); otherwise pair 1 over 0..H1 from the A end (wa at h = 0) and pair 2
 * over H..H1 from the G end (wa at h = H), both ending at the split h = H1.
 * Each piece's two face lines are made once for both of its heights. */
static int mft__connector_pairs_faces(const mft_model *M, const double *q, int j, mft__sc wa[2],
                                      mft__sc wb[2], double L[2])
{
    mft__face_line lk, ln;
    mft__face_lines(M, q, j, 0, &lk, &ln);
    if (!mft__face_split(M, j, 1) && !mft__face_split(M, j + 1, 0)) {
        mft__face_gap(M, q, j, &lk, &ln, 0.0, &wa[0]);
        mft__face_gap(M, q, j, &lk, &ln, M->H, &wb[0]);
        L[0] = M->H;
        return 1;
    }
    mft__face_gap(M, q, j, &lk, &ln, 0.0, &wa[0]);
    mft__face_gap(M, q, j, &lk, &ln, M->H1, &wb[0]);
    mft__face_lines(M, q, j, 1, &lk, &ln);
    mft__face_gap(M, q, j, &lk, &ln, M->H, &wa[1]);
    mft__face_gap(M, q, j, &lk, &ln, M->H1, &wb[1]);
    L[0] = M->H1;
    L[1] = M->H2;
    return 2;
}

/* 1 when pair 2's G-end elongation is gamma itself (as pair 1's A end): Eq. 15
 * as written, or faces whose G ends the chain places at gap gamma (a split
 * downstream face behind a TPC from a split face or an SPC from a whole one). */
static int mft__connector_top_is_gamma(const mft_model *M, int j)
{
    int ks = mft__face_split(M, j, 1), ns = mft__face_split(M, j + 1, 0);
    if (!mft__faces_form(M, j)) return 1;
    return ns && (M->con[j] == MFT_CON_TPC ? ks : !ks);
}

/* 1 when some connector's contact gap is the soft-min over two ends a face
 * apart (face gaps with a G end that is not gamma: the case the
 * relaxation's Newton finish is for, docs/MODEL.md §8); never under Eq. 15. */
static int mft__has_two_ended_gap(const mft_model *M)
{
    int j;
    for (j = 0; j + 1 < M->N; ++j)
        if (mft__faces_form(M, j) && (mft__face_split(M, j, 1) || mft__face_split(M, j + 1, 0)) &&
            !mft__connector_top_is_gamma(M, j)) return 1;
    return 0;
}

/* Pair p of connector j: strip length L, end elongations wa (x=0), wb (x=L)
 * (Eq. 15, or the face gaps above). Angles enter through the module's own
 * frame (sig*phi). */
static int mft__connector_pairs(const mft_model *M, const double *q, int j, mft__sc wa[2],
                                mft__sc wb[2], double L[2])
{
    int gi = MFT__IG(M, j), k = j, n = j + 1, p, np;
    if (mft__faces_form(M, j)) return mft__connector_pairs_faces(M, q, j, wa, wb, L);
    np = M->con[j] == MFT_CON_SPC ? 1 : 2;
    for (p = 0; p < np; ++p) {
        int a;
        mft__sc_zero(&wa[p]); mft__sc_zero(&wb[p]);
        a = mft__sc_var(&wa[p], gi); wa[p].v = q[gi]; wa[p].g[a] = 1.0;
        a = mft__sc_var(&wb[p], gi); wb[p].v = q[gi]; wb[p].g[a] = 1.0;
    }
    if (np == 1) {
        /* SPC: w(x) = gamma - x tan(phi1 of the downstream module), x in [0,H] */
        int gp = MFT__IP1(n), sg = mft__csig(M, n);
        double al = sg * q[gp], t = tan(al), s2 = 1.0 + t * t;
        int a = mft__sc_var(&wb[0], gp);
        L[0] = M->H;
        wb[0].v -= M->H * t;
        wb[0].g[a] -= M->H * sg * s2;
        wb[0].h[a][a] -= M->H * 2.0 * s2 * t;
    } else {
        /* TPC: w(x_p) = gamma + x_p [tan(phi_p^(n)) - tan(phi_p^(k))], x_p in [0,H_p] */
        for (p = 0; p < 2; ++p) {
            int gn = p == 0 ? MFT__IP1(n) : MFT__IP2(n), gk = p == 0 ? MFT__IP1(k) : MFT__IP2(k);
            double Lp = p == 0 ? M->H1 : M->H2;
            int sn_ = mft__csig(M, n), sk_ = mft__csig(M, k);
            double tn = tan(sn_ * q[gn]), tk = tan(sk_ * q[gk]);
            double sn = 1.0 + tn * tn, sk = 1.0 + tk * tk;
            int an = mft__sc_var(&wb[p], gn), ak = mft__sc_var(&wb[p], gk);
            L[p] = Lp;
            wb[p].v += Lp * (tn - tk);
            wb[p].g[an] += Lp * sn_ * sn;
            wb[p].g[ak] -= Lp * sk_ * sk;
            wb[p].h[an][an] += Lp * 2.0 * sn * tn;
            wb[p].h[ak][ak] -= Lp * 2.0 * sk * tk;
        }
    }
    return np;
}

MFT__DEF int mft_connector_elongations(const mft_model *M, const double *q, int j, double w[4])
{
    mft__sc wa[2], wb[2];
    double L[2];
    int np, p;
    if (!w || mft__kin_bad(M, q, j, M ? M->N - 1 : 0)) return MFT_ERR_ARG;
    np = mft__connector_pairs(M, q, j, wa, wb, L);
    for (p = 0; p < np; ++p) { w[2 * p] = wa[p].v; w[2 * p + 1] = wb[p].v; }
    return np;
}

/* The connector's contact gap (Eq. 20): the most restrictive end elongation.
 * The literal min is non-smooth, and at the reference state all ends tie
 * (w = gamma everywhere), so a semismooth Newton flips its active minimiser
 * from one iteration to the next and cycles. We use the soft-min at the
 * smoothing scale of the SFB function, tau = eps:
 *     w_d = m - tau log((1/n) sum_i exp(-(w_i - m)/tau)),  m = min_i w_i,
 * over the n distinct end values (Eq. 15: SPC gamma, gamma - H tan phi1; TPC
 * gamma and the two far ends; face gaps: also the G end where it is not
 * gamma). It equals the min where all ends tie (the reference
 * state) and lies at most tau*log(n) above it once one end is a few tau below
 * the others, and where ends tie under contact it gives the
 * two-point resistance to relative rotation that a single min cannot
 * (docs/MODEL.md). d w_d = sum p_i d w_i, p_i the soft-max weights;
 * d2 w_d = sum p_i d2 w_i - (1/tau)(sum p_i dw_i dw_i^T - dw_d dw_d^T). */
/* the gap from connector j's np pairs (wa, wb) as mft__connector_pairs gives them */
static void mft__connector_gap_of(const mft_model *M, int j, const mft__sc wa[2], const mft__sc wb[2], int np,
                                  mft__sc *gap)
{
    const mft__sc *e[4];
    double m, S = 0.0, p[4], tau = M->eps > 0.0 ? M->eps : 1e-12;
    int ne = 0, i, a, b, k;
    e[ne++] = &wa[0];
    for (i = 0; i < np; ++i) e[ne++] = &wb[i];
    if (np == 2 && !mft__connector_top_is_gamma(M, j)) e[ne++] = &wa[1];
    m = e[0]->v;
    for (i = 1; i < ne; ++i) if (e[i]->v < m) m = e[i]->v;
    for (i = 0; i < ne; ++i) { p[i] = exp(-(e[i]->v - m) / tau); S += p[i]; }
    for (i = 0; i < ne; ++i) p[i] /= S;
    mft__sc_zero(gap);
    gap->v = m - tau * log(S / ne); /* normalised: exact where all ends tie (q = 0) */
    for (i = 0; i < ne; ++i) mft__sc_axpy(gap, e[i], p[i]);
    /* curvature of the soft-min: -(1/tau) (sum p_i g_i g_i^T - g g^T) */
    for (i = 0; i < ne; ++i) {
        double gi[MFT__SC_MAX];
        memset(gi, 0, sizeof gi);
        for (k = 0; k < e[i]->n; ++k) gi[mft__sc_var(gap, e[i]->idx[k])] = e[i]->g[k];
        for (a = 0; a < gap->n; ++a)
            for (b = 0; b < gap->n; ++b) gap->h[a][b] -= p[i] * gi[a] * gi[b] / tau;
    }
    for (a = 0; a < gap->n; ++a)
        for (b = 0; b < gap->n; ++b) gap->h[a][b] += gap->g[a] * gap->g[b] / tau;
}
static void mft__connector_gap(const mft_model *M, const double *q, int j, mft__sc *gap)
{
    mft__sc wa[2], wb[2];
    double L[2];
    int np = mft__connector_pairs(M, q, j, wa, wb, L);
    mft__connector_gap_of(M, j, wa, wb, np, gap);
}

/* 7 >>contact : smoothed Fischer-Burmeister function (Eq. 2). */
static double mft__sfb(double w, double lam, double eps, double *dw, double *dl)
{
    double s = sqrt(w * w + lam * lam + eps * eps);
    if (s > 0.0) { *dw = w / s - 1.0; *dl = lam / s - 1.0; }
    else { *dw = -1.0; *dl = -1.0; } /* eps = 0 at the kink: a generalised derivative */
    return s - (w + lam);
}

/* 8 >>chain : T_j of Eq. 25 for interface j as a function of up to four
 * coordinates, with first and second derivatives; the last factor is the end
 * point [X_P; 1] stored as the third column of a 3x3 matrix. */
typedef struct mft__factor {
    int    nv;
    int    idx[4];
    double F[9];
    double dF[4][9];
    double d2F[4][4][9];
} mft__factor;

/* the first `rows` rows of the 3x3 product A B into C (C may be A or B) */
static inline void mft__mat_rows_mul(const double *A, const double *B, double *C, int rows)
{
    int i, k;
    double T[9];
    for (i = 0; i < rows; ++i)
        for (k = 0; k < 3; ++k) T[3 * i + k] = A[3 * i] * B[k] + A[3 * i + 1] * B[3 + k] + A[3 * i + 2] * B[6 + k];
    memcpy(C, T, (size_t)(3 * rows) * sizeof *T);
}
static void mft__mat3_mul(const double *A, const double *B, double *C) { mft__mat_rows_mul(A, B, C, 3); }
/* rows 0 and 1 of A B into C[0..5] (C may be A), each entry as mft__mat3_mul
 * computes it: where only the z and s rows of a product are used */
static inline void mft__mat23_mul(const double *A, const double *B, double *C) { mft__mat_rows_mul(A, B, C, 2); }
/* row 0 alone (C may be A), each entry as above */
static inline void mft__mat13_mul(const double *A, const double *B, double *C)
{
    double c0 = A[0] * B[0] + A[1] * B[3] + A[2] * B[6], c1 = A[0] * B[1] + A[1] * B[4] + A[2] * B[7];
    C[2] = A[0] * B[2] + A[1] * B[5] + A[2] * B[8];
    C[0] = c0; C[1] = c1;
}
/* rows 0..nr-1 (nr 1 or 2) */
#define mft__mat2r_mul(A, B, C, nr) ((nr) == 2 ? mft__mat23_mul(A, B, C) : mft__mat13_mul(A, B, C))

/* The module's own translation as it enters the reconstruction: u under the
 * literal chain, 0 under the clamped chain (docs/MODEL.md §5). */
static double mft__own_u(const mft_model *M, const double *q, int m)
{
    return M->chain == MFT_CHAIN_LITERAL ? q[MFT__IU(m)] : 0.0;
}

/* Clamped chain factor of interface j (docs/MODEL.md §5). The upstream module
 * k's downstream face passes through b = p + R(theta)[l - p_z, 0] (node B of a
 * standard module, node A of one mirrored in z), theta = phi1 of module k,
 * p = (p_z, 0) its node A in its u-free local frame (p_z = 0, or l when it is
 * mirrored in z). The downstream module n's upstream face starts at c in its
 * local frame: node A = (0, 0), or, mirrored in z, node B = (l (1 - cos psi),
 * -l sin psi), psi = phi1 of module n (its face B-C turns about A, a module
 * length away). The frame of n is placed so that c lands at gap gamma from b:
 *   SPC: T = [R(theta), b + R(theta)([gamma, 0] - c)]  (rotated with the face, Eq. 22)
 *   TPC: T = [I,        b + [gamma, 0] - c]            (no rotation, Eq. 22)
 * Coordinates: theta, gamma (and psi when n is mirrored in z). */
static void mft__chain_factor_clamped(const mft_model *M, const double *q, int j, mft__factor *f)
{
    int k = j, n = j + 1, tpc = M->con[j] == MFT_CON_TPC, zn = M->mir[n] == 2, r, v, w;
    double pz = M->mir[k] == 2 ? M->l : 0.0, L = M->l - pz, g = q[MFT__IG(M, j)];
    double th = q[MFT__IP1(k)], c = cos(th), s = sin(th);
    double ps = zn ? q[MFT__IP1(n)] : 0.0, cp = cos(ps), sp = sin(ps);
    /* a = [gamma, 0] - c and its partials: [0] gamma, [1] psi; a_pp = d2a/dpsi2 */
    double a[2], ag[2] = {1.0, 0.0}, ap[2], app[2];
    double Rt[4], R1[4], R2[4], bt[2], b1[2], b2[2];
    a[0] = g - (zn ? M->l * (1.0 - cp) : 0.0);
    a[1] = zn ? M->l * sp : 0.0;
    ap[0] = zn ? -M->l * sp : 0.0; ap[1] = zn ? M->l * cp : 0.0;
    app[0] = zn ? -M->l * cp : 0.0; app[1] = zn ? -M->l * sp : 0.0;
    /* rotation part (identity for a TPC) and its theta derivatives */
    if (tpc) { Rt[0] = 1; Rt[1] = 0; Rt[2] = 0; Rt[3] = 1; memset(R1, 0, sizeof R1); memset(R2, 0, sizeof R2); }
    else {
        Rt[0] = c;  Rt[1] = -s; Rt[2] = s;  Rt[3] = c;
        R1[0] = -s; R1[1] = -c; R1[2] = c;  R1[3] = -s;
        R2[0] = -c; R2[1] = s;  R2[2] = -s; R2[3] = -c;
    }
    bt[0] = pz + c * L; bt[1] = s * L;
    b1[0] = -s * L;     b1[1] = c * L;
    b2[0] = -c * L;     b2[1] = -s * L;
    memset(f, 0, sizeof *f);
    f->nv = zn ? 3 : 2;
    f->idx[0] = MFT__IP1(k); f->idx[1] = MFT__IG(M, j);
    if (zn) f->idx[2] = MFT__IP1(n);
    f->F[8] = 1.0;
    for (r = 0; r < 2; ++r) {
        for (v = 0; v < 2; ++v) {
            f->F[3 * r + v] = Rt[2 * r + v];
            f->dF[0][3 * r + v] = R1[2 * r + v];
            f->d2F[0][0][3 * r + v] = R2[2 * r + v];
        }
        w = 3 * r + 2;
        f->F[w] = bt[r] + Rt[2 * r] * a[0] + Rt[2 * r + 1] * a[1];
        f->dF[0][w] = b1[r] + R1[2 * r] * a[0] + R1[2 * r + 1] * a[1];
        f->dF[1][w] = Rt[2 * r] * ag[0] + Rt[2 * r + 1] * ag[1];
        f->d2F[0][0][w] = b2[r] + R2[2 * r] * a[0] + R2[2 * r + 1] * a[1];
        f->d2F[0][1][w] = f->d2F[1][0][w] = R1[2 * r] * ag[0] + R1[2 * r + 1] * ag[1];
        if (zn) {
            f->dF[2][w] = Rt[2 * r] * ap[0] + Rt[2 * r + 1] * ap[1];
            f->d2F[0][2][w] = f->d2F[2][0][w] = R1[2 * r] * ap[0] + R1[2 * r + 1] * ap[1];
            f->d2F[2][2][w] = Rt[2 * r] * app[0] + Rt[2 * r + 1] * app[1];
        }
    }
}

static void mft__chain_factor(const mft_model *M, const double *q, int j, mft__factor *f)
{
    int k = j, n = j + 1;
    if (M->chain != MFT_CHAIN_LITERAL) { mft__chain_factor_clamped(M, q, j, f); return; }
    {
    /* Eq. 24; zn = -1 for a module mirrored in z, whose own translation u_n runs
     * along -z, so that Delta still cancels it (docs/MODEL.md §5) */
    double zn = M->mir[n] == 2 ? -1.0 : 1.0, zk = M->mir[k] == 2 ? -1.0 : 1.0;
    double D = q[MFT__IG(M, j)] - zn * q[MFT__IU(n)] + M->l;
    memset(f, 0, sizeof *f);
    if (M->con[j] == MFT_CON_TPC) {
        f->nv = 2;
        f->idx[0] = MFT__IG(M, j); f->idx[1] = MFT__IU(n);
        f->F[0] = f->F[4] = f->F[8] = 1.0;
        f->F[2] = D;
        f->dF[0][2] = 1.0; f->dF[1][2] = -zn;
    } else {
        double th = q[MFT__IP1(k)], c = cos(th), s = sin(th), t = tan(th), s2 = 1.0 + t * t;
        /* pivot p = node A of module k in its local frame: [pz, 0], pz = a + zk u_k */
        double uk = (M->mir[k] == 2 ? M->l : 0.0) + zk * q[MFT__IU(k)];
        f->nv = 4;
        f->idx[0] = MFT__IP1(k); f->idx[1] = MFT__IU(k); f->idx[2] = MFT__IG(M, j); f->idx[3] = MFT__IU(n);
        /* H^SPC: rotation theta about p = [u_k, 0] (node A of module k); then a = D [1, tan theta] */
        f->F[0] = c; f->F[1] = -s; f->F[2] = uk * (1.0 - c) + D;
        f->F[3] = s; f->F[4] = c;  f->F[5] = -s * uk + D * t;
        f->F[8] = 1.0;
        /* d/dtheta */
        f->dF[0][0] = -s; f->dF[0][1] = -c; f->dF[0][2] = uk * s;
        f->dF[0][3] = c;  f->dF[0][4] = -s; f->dF[0][5] = -c * uk + D * s2;
        /* d/du_k */
        f->dF[1][2] = zk * (1.0 - c); f->dF[1][5] = -zk * s;
        /* d/dgamma, d/du_n */
        f->dF[2][2] = 1.0; f->dF[2][5] = t;
        f->dF[3][2] = -zn; f->dF[3][5] = -zn * t;
        /* second derivatives */
        f->d2F[0][0][0] = -c; f->d2F[0][0][1] = s; f->d2F[0][0][2] = uk * c;
        f->d2F[0][0][3] = -s; f->d2F[0][0][4] = -c; f->d2F[0][0][5] = s * uk + 2.0 * D * s2 * t;
        f->d2F[0][1][2] = zk * s; f->d2F[0][1][5] = -zk * c;
        f->d2F[0][2][5] = s2; f->d2F[0][3][5] = -zn * s2;
        memcpy(f->d2F[1][0], f->d2F[0][1], sizeof f->d2F[0][1]);
        memcpy(f->d2F[2][0], f->d2F[0][2], sizeof f->d2F[0][2]);
        memcpy(f->d2F[3][0], f->d2F[0][3], sizeof f->d2F[0][3]);
    }
    }
}

/* Own-frame position of the material point r0 (standard reference coordinates)
 * of element e (1 or 2) of module m: Eq. 9 with the pivot added back, own-frame
 * angle al = sig*phi_e. d1, d2 (may be NULL): derivatives in phi_e. */
static void mft__own_point(const mft_model *M, const double *q, int m, int e, const double r0[2],
                           double out[2], double d1[2], double d2[2])
{
    int sg = M->sig[m];
    double al = sg * q[e == 1 ? MFT__IP1(m) : MFT__IP2(m)], c = cos(al), s = sin(al), d[2], pv[2];
    pv[0] = 0.0; pv[1] = e == 1 ? 0.0 : M->H;
    d[0] = r0[0] - pv[0]; d[1] = r0[1] - pv[1];
    out[0] = c * d[0] - s * d[1] + pv[0] + mft__own_u(M, q, m);
    out[1] = s * d[0] + c * d[1] + pv[1];
    if (d1) { d1[0] = sg * (-s * d[0] - c * d[1]); d1[1] = sg * (c * d[0] - s * d[1]); }
    if (d2) { d2[0] = -(c * d[0] - s * d[1]); d2[1] = -(s * d[0] + c * d[1]); }
}

/* From the module's own (standard) frame to its local frame in the chain:
 * identity, mirror in s (z, -s), or mirror in z (l - z, s). lin: diagonal of
 * the linear part. */
static void mft__mirror(const mft_model *M, int m, const double in[2], double out[2], double lin[2])
{
    lin[0] = M->mir[m] == 2 ? -1.0 : 1.0;
    lin[1] = M->mir[m] == 1 ? -1.0 : 1.0;
    out[0] = lin[0] * in[0] + (M->mir[m] == 2 ? M->l : 0.0);
    out[1] = lin[1] * in[1];
}

static void mft__local_point(const mft_model *M, const double *q, int m, int e, const double r0[2],
                             double out[2])
{
    double own[2], lin[2];
    mft__own_point(M, q, m, e, r0, own, NULL, NULL);
    mft__mirror(M, m, own, out, lin);
}

/* The end point: the material point on the last module's downstream face at
 * height end_s (own frame (l, end_s) on element 1; for a module mirrored in z
 * the downstream face is the split face z_own = 0, element 1 below H1,
 * element 2 above). */
static int mft__end_point_ref(const mft_model *M, double r0[2])
{
    int m = M->N - 1;
    if (M->mir[m] == 2) { r0[0] = 0.0; r0[1] = M->end_s; return M->end_s < M->H1 ? 1 : 2; }
    r0[0] = M->l; r0[1] = M->end_s;
    return 1;
}

static void mft__end_factor(const mft_model *M, const double *q, mft__factor *f)
{
    int m = M->N - 1, e;
    double r0[2], own[2], d1[2], d2[2], lin[2], loc[2];
    e = mft__end_point_ref(M, r0);
    mft__own_point(M, q, m, e, r0, own, d1, d2);
    mft__mirror(M, m, own, loc, lin);
    memset(f, 0, sizeof *f);
    f->nv = 2;
    f->idx[0] = e == 1 ? MFT__IP1(m) : MFT__IP2(m); f->idx[1] = MFT__IU(m);
    f->F[2] = loc[0]; f->F[5] = loc[1]; f->F[8] = 1.0;
    f->dF[0][2] = lin[0] * d1[0]; f->dF[0][5] = lin[1] * d1[1];
    f->dF[1][2] = M->chain == MFT_CHAIN_LITERAL ? lin[0] : 0.0;
    f->d2F[0][0][2] = lin[0] * d2[0]; f->d2F[0][0][5] = lin[1] * d2[1];
}

/* cz (row z of B) . su + cs (row s) . su; nr = 1: row z only (cs = 0) */
static inline double mft__end_w(const double *B, const double *su, double cz, double cs, int nr)
{
    double w0 = B[0] * su[0] + B[1] * su[1] + B[2] * su[2];
    if (nr == 1) return cz * w0;
    return cz * w0 + cs * (B[3] * su[0] + B[4] * su[1] + B[5] * su[2]);
}

/* End point P (global) with gradients gz, gs (nq, may be NULL) and, if Hs is
 * not NULL, Hs[a*ld+b] += cz d2Pz + cs d2Ps. */
static void mft__chain_end(const mft_model *M, const double *q, double P[2], double *gz, double *gs,
                           double *Hs, int ld, double cz, double cs)
{
    /* up to 64 factors on the stack, more from the heap (a chain of
     * thousands of modules would overflow the stack) */
    mft__factor fac_s[64], *fac = fac_s;
    double pre_s[64][9], suf_s[64][3], (*pre)[9] = pre_s, (*suf)[3] = suf_s;
    void *heap = NULL;
    int K = M->N, i, jj, a, b, r, nr;
    if (K > 64) {
        heap = MFT_MALLOC((sizeof(mft__factor) + 12 * sizeof(double)) * (size_t)K, M->alloc_ctx);
        if (!heap) {
            P[0] = P[1] = HUGE_VAL - HUGE_VAL; /* NaN: the residual reports MFT_ERR_NONFINITE */
            if (gz) memset(gz, 0, sizeof(double) * (size_t)M->nq);
            if (gs) memset(gs, 0, sizeof(double) * (size_t)M->nq);
            return;
        }
        pre = (double (*)[9])heap;
        suf = (double (*)[3])(void *)((double *)heap + 9 * (size_t)K);
        fac = (mft__factor *)(void *)((double *)heap + 12 * (size_t)K);
    }
    for (i = 0; i + 1 < K; ++i) mft__chain_factor(M, q, i, &fac[i]);
    mft__end_factor(M, q, &fac[K - 1]);
    memset(pre[0], 0, sizeof pre[0]);
    pre[0][0] = pre[0][4] = pre[0][8] = 1.0;
    for (i = 1; i < K; ++i) mft__mat3_mul(pre[i - 1], fac[i - 1].F, pre[i]);
    suf[K - 1][0] = 0.0; suf[K - 1][1] = 0.0; suf[K - 1][2] = 1.0; /* picks column 2 */
    for (i = K - 2; i >= 0; --i)
        for (r = 0; r < 3; ++r)
            suf[i][r] = fac[i + 1].F[3 * r] * suf[i + 1][0] + fac[i + 1].F[3 * r + 1] * suf[i + 1][1] +
                        fac[i + 1].F[3 * r + 2] * suf[i + 1][2];
    {
        double Pf[9];
        mft__mat3_mul(pre[K - 1], fac[K - 1].F, Pf);
        P[0] = Pf[2]; P[1] = Pf[5];
    }
    if (gz) memset(gz, 0, sizeof(double) * (size_t)M->nq);
    if (gs) memset(gs, 0, sizeof(double) * (size_t)M->nq);
    /* nr: the rows of the products that are read, z and s, or z alone when
     * neither gs nor the s part of Hs is asked for (displacement control:
     * cs = 0; the terms left out would add cs * w1 = 0) */
    nr = gs || cs != 0.0 ? 2 : 1;
    for (i = 0; i < K; ++i) {
        for (a = 0; a < fac[i].nv; ++a) {
            double A[6], v[3]; /* rows z and s of the products (row 2 is not read) */
            mft__mat2r_mul(pre[i], fac[i].dF[a], A, nr);
            for (r = 0; r < nr; ++r) v[r] = A[3 * r] * suf[i][0] + A[3 * r + 1] * suf[i][1] + A[3 * r + 2] * suf[i][2];
            if (gz) gz[fac[i].idx[a]] += v[0];
            if (gs) gs[fac[i].idx[a]] += v[1];
            if (!Hs) continue;
            for (b = 0; b < fac[i].nv; ++b) {
                double B[6];
                mft__mat2r_mul(pre[i], fac[i].d2F[a][b], B, nr);
                Hs[fac[i].idx[a] * ld + fac[i].idx[b]] += mft__end_w(B, suf[i], cz, cs, nr);
            }
            /* cross terms with later factors */
            {
                double Bm[6];
                memcpy(Bm, A, sizeof A);
                for (jj = i + 1; jj < K; ++jj) {
                    for (b = 0; b < fac[jj].nv; ++b) {
                        double C[6], w;
                        int ia = fac[i].idx[a], ib = fac[jj].idx[b];
                        mft__mat2r_mul(Bm, fac[jj].dF[b], C, nr);
                        w = mft__end_w(C, suf[jj], cz, cs, nr);
                        Hs[ia * ld + ib] += w;
                        Hs[ib * ld + ia] += w;
                    }
                    mft__mat2r_mul(Bm, fac[jj].F, Bm, nr);
                }
            }
        }
    }
    if (heap) MFT_FREE(heap, M->alloc_ctx);
}

/* End slope: SPC interfaces carry phi1 of their upstream module (Eq. 22),
 * plus the rotation of module N-1's element 1. Linear in q. */
static double mft__end_slope(const mft_model *M, const double *q, double *g)
{
    double r0[2];
    int e = mft__end_point_ref(M, r0), ie = e == 1 ? MFT__IP1(M->N - 1) : MFT__IP2(M->N - 1), j;
    double th = q[ie];
    if (g) { memset(g, 0, sizeof(double) * (size_t)M->nq); g[ie] = 1.0; }
    for (j = 0; j + 1 < M->N; ++j)
        if (M->con[j] == MFT_CON_SPC) { th += q[MFT__IP1(j)]; if (g) g[MFT__IP1(j)] += 1.0; }
    return th;
}

/* Reference end point P0 (q = 0), computed once by mft_model_init. */
static void mft__end_ref_compute(const mft_model *M, double P0[2])
{
    double z[4 * MFT_MAX_MODULES];
    memset(z, 0, sizeof z);
    mft__chain_end(M, z, P0, NULL, NULL, NULL, 0, 0.0, 0.0);
}
static void mft__end_ref(const mft_model *M, double P0[2]) { P0[0] = M->end0[0]; P0[1] = M->end0[1]; }

MFT__DEF mft_result mft_end_outputs(const mft_model *M, const double *q, mft_end *out)
{
    double P[2], P0[2];
    if (!out) return MFT_ERR_ARG;
    if (mft__kin_bad(M, q, 0, 1)) { out->uz = out->us = out->theta = out->reaction = 0.0 * HUGE_VAL; return MFT_ERR_ARG; }
    mft__chain_end(M, q, P, NULL, NULL, NULL, 0, 0.0, 0.0);
    mft__end_ref(M, P0);
    out->uz = P[0] - P0[0];
    out->us = P[1] - P0[1];
    out->theta = mft__end_slope(M, q, NULL);
    out->reaction = 0.0;
    return MFT_OK;
}

MFT__DEF mft_result mft_global_nodes(const mft_model *M, const double *q, double *X)
{
    double T[9];
    int m, nd;
    if (!X || mft__kin_bad(M, q, 0, 1)) return MFT_ERR_ARG;
    memset(T, 0, sizeof T);
    T[0] = T[4] = T[8] = 1.0;
    for (m = 0; m < M->N; ++m) {
        if (m > 0) {
            mft__factor f;
            mft__chain_factor(M, q, m - 1, &f);
            mft__mat3_mul(T, f.F, T);
        }
        for (nd = 0; nd < MFT_NODES; ++nd) {
            double loc[2];
            int e = (nd == MFT_NODE_E || nd == MFT_NODE_F || nd == MFT_NODE_G) ? 2 : 1;
            mft__local_point(M, q, m, e, M->node0[nd], loc);
            X[(m * MFT_NODES + nd) * 2 + 0] = T[0] * loc[0] + T[1] * loc[1] + T[2];
            X[(m * MFT_NODES + nd) * 2 + 1] = T[3] * loc[0] + T[4] * loc[1] + T[5];
        }
    }
    return MFT_OK;
}

/* Admissibility of a converged step (docs/MODEL.md §8b), shared by the
 * drivers' accept paths: x is the new state, xprev the last accepted one
 * (may be NULL). Inadmissible: a non-finite coordinate or energy, an element
 * rotation beyond a quarter turn (past it the elements pass through each
 * other, which the end-point contacts of S7 cannot see), a rotation jump
 * beyond an eighth of a turn or a translation/gap jump beyond one module
 * length in one step (a Newton iterate that wandered to another branch of
 * the trigonometric kinematics, not a snap: the snaps of the studies move
 * gamma by < 2 mm and angles by < 0.3 rad). */
#define MFT__ADMIT_PHI  (0.5 * MFT__PI)
#define MFT__ADMIT_DPHI (0.25 * MFT__PI)
static int mft__step_admissible(const mft_model *M, const mft_load *load, const double *x, const double *xprev)
{
    mft_energies e;
    int i;
    for (i = 0; i < M->nq; ++i) {
        int ang = i < 3 * M->N && i % 3 != 0;
        if (!mft__finite(x[i])) return MFT_ERR_INADMISSIBLE;
        if (ang && fabs(x[i]) > MFT__ADMIT_PHI) return MFT_ERR_INADMISSIBLE;
        if (xprev && fabs(x[i] - xprev[i]) > (ang ? MFT__ADMIT_DPHI : M->l)) return MFT_ERR_INADMISSIBLE;
    }
    mft_energies_eval(M, load, x, &e);
    if (!mft__finite(e.total) || !mft__finite(e.contact)) return MFT_ERR_INADMISSIBLE;
    return MFT_OK;
}

/* 9 >>assembly */
/* Where a Jacobian goes: a dense row-major matrix (H, ld), the structured
 * band of the block-tridiagonal system (B with layout L, docs/MODEL.md
 * "structured solve"), or nowhere (both NULL). */
struct mft__blay;
typedef struct mft__jsink {
    double           *H;
    int               ld;
    struct mft__blay *L;
    double           *B;
} mft__jsink;
static void mft__badd(struct mft__blay *L, double *B, int pi, int pk, double v);
static const int *mft__blay_perm(const struct mft__blay *L);
static int mft__jon(const mft__jsink *s) { return s && (s->H || s->B); }
static void mft__jadd(const mft__jsink *s, int i, int k, double v)
{
    if (s->B) { const int *p = mft__blay_perm(s->L); mft__badd(s->L, s->B, p[i], p[k], v); }
    else s->H[(size_t)i * (size_t)s->ld + (size_t)k] += v;
}
static void mft__acc_g(double *g, const mft__sc *s, double c)
{
    int i;
    for (i = 0; i < s->n; ++i) g[s->idx[i]] += c * s->g[i];
}
static void mft__acc_hh(double *H, int ld, const mft__sc *a, const mft__sc *b, double c)
{
    int i, k;
    for (i = 0; i < a->n; ++i)
        for (k = 0; k < b->n; ++k) H[a->idx[i] * ld + b->idx[k]] += c * a->g[i] * b->g[k];
}
static void mft__jacc_h2(const mft__jsink *J, const mft__sc *s, double c)
{
    int i, k, n = s->n;
    if (J->B) {
        for (i = 0; i < n; ++i)
            for (k = 0; k < n; ++k) mft__jadd(J, s->idx[i], s->idx[k], c * s->h[i][k]);
        return;
    }
    for (i = 0; i < n; ++i) {
        double *row = J->H + (size_t)s->idx[i] * (size_t)J->ld;
        const double *hi = s->h[i];
        for (k = 0; k < n; ++k) row[s->idx[k]] += c * hi[k];
    }
}
static void mft__jacc_hh(const mft__jsink *J, const mft__sc *a, const mft__sc *b, double c)
{
    int i, k;
    if (J->B) {
        for (i = 0; i < a->n; ++i)
            for (k = 0; k < b->n; ++k) mft__jadd(J, a->idx[i], b->idx[k], c * a->g[i] * b->g[k]);
        return;
    }
    for (i = 0; i < a->n; ++i)
        for (k = 0; k < b->n; ++k) J->H[a->idx[i] * J->ld + b->idx[k]] += c * a->g[i] * b->g[k];
}

/* Strip energy through its end elongations, chain rule into g and H. */
static double mft__acc_strip(const mft_law *law, double L, const mft__sc *wa, const mft__sc *wb,
                             double *g, const mft__jsink *H)
{
    double e, gg[2], hh[3];
    e = mft_strip_energy(law, L, wa->v, wb->v, gg, hh);
    if (g) { mft__acc_g(g, wa, gg[0]); mft__acc_g(g, wb, gg[1]); }
    if (mft__jon(H)) {
        mft__jacc_hh(H, wa, wa, hh[0]);
        mft__jacc_hh(H, wa, wb, hh[1]);
        mft__jacc_hh(H, wb, wa, hh[1]);
        mft__jacc_hh(H, wb, wb, hh[2]);
        mft__jacc_h2(H, wa, gg[0]);
        mft__jacc_h2(H, wb, gg[1]);
    }
    return e;
}

/* Internal energy: helical and connector parts, gradient and Hessian
 * accumulated (g, H may be NULL). */
/* the helical strip of module m, the strips of connector j (the terms of
 * mft__internal, one at a time: the structured assembly interleaves them) */
/* ws (NULL: not wanted): keeps w0, wa for the module's contact terms */
static void mft__asm_helical(const mft_model *M, const double *q, int m, double *g, const mft__jsink *H, double *eh,
                             mft__sc *ws)
{
    mft__sc w[2], *p = ws ? ws : w;
    mft__module_w2(M, q, m, p);
    *eh += mft__acc_strip(&M->helic[m], M->a, &p[0], &p[1], g, H);
}
/* gap (NULL: not wanted): connector j's contact gap from the same pairs, so
 * that an assembly computes the face gaps once for both uses */
static void mft__asm_connector(const mft_model *M, const double *q, int j, double *g, const mft__jsink *H, double *ec,
                               mft__sc *gap)
{
    mft__sc wa[2], wb[2];
    double L[2];
    int np = mft__connector_pairs(M, q, j, wa, wb, L), p;
    for (p = 0; p < np; ++p) *ec += mft__acc_strip(&M->circ[j], L[p], &wa[p], &wb[p], g, H);
    if (gap) mft__connector_gap_of(M, j, wa, wb, np, gap);
}
/* gaps: the contact gaps of connectors 0..ngap-1 as a by-product (ngap = 0:
 * none); ws: w0, wa of modules 0..ngap (2 per module, NULL: none) */
static void mft__internal(const mft_model *M, const double *q, double *g, const mft__jsink *H,
                          double *eh, double *ec, mft__sc *gaps, int ngap, mft__sc *ws)
{
    int m, j;
    *eh = *ec = 0.0;
    for (m = 0; m < M->N; ++m) mft__asm_helical(M, q, m, g, H, eh, ws && m <= ngap ? &ws[2 * m] : NULL);
    for (j = 0; j + 1 < M->N; ++j) mft__asm_connector(M, q, j, g, H, ec, j < ngap ? &gaps[j] : NULL);
}

/* External work W_ext = Fz (Pz-P0z) + Fs (Ps-P0s) + M theta. */
static double mft__external(const mft_model *M, const mft_load *ld_, const double *q, double *g,
                            double *H, int ld)
{
    double P[2], P0[2], gz[4 * MFT_MAX_MODULES], gs[4 * MFT_MAX_MODULES], gt[4 * MFT_MAX_MODULES], W;
    int i;
    if (!ld_) return 0.0;
    if (ld_->Fz == 0.0 && ld_->Fs == 0.0 && ld_->M == 0.0) return 0.0;
    mft__chain_end(M, q, P, gz, gs, H, ld, -ld_->Fz, -ld_->Fs); /* H gets -d2W */
    mft__end_ref(M, P0);
    W = ld_->Fz * (P[0] - P0[0]) + ld_->Fs * (P[1] - P0[1]) + ld_->M * mft__end_slope(M, q, gt);
    if (g)
        for (i = 0; i < M->nq; ++i) g[i] -= ld_->Fz * gz[i] + ld_->Fs * gs[i] + ld_->M * gt[i];
    return W;
}

MFT__DEF double mft_potential(const mft_model *M, const mft_load *load, const double *q, double *g,
                              double *Hs)
{
    double eh, ec, W;
    mft__jsink hs;
    if (mft__kin_bad(M, q, 0, 1) || mft__load_check(load, "", NULL) != MFT_OK) return 0.0 * HUGE_VAL;
    hs.H = Hs; hs.ld = M->nq; hs.L = NULL; hs.B = NULL;
    if (g) memset(g, 0, sizeof(double) * (size_t)M->nq);
    if (Hs) memset(Hs, 0, sizeof(double) * (size_t)M->nq * (size_t)M->nq);
    mft__internal(M, q, g, &hs, &eh, &ec, NULL, 0, NULL);
    W = mft__external(M, load, q, g, Hs, M->nq);
    return eh + ec - W;
}

/* The D/E contact of a helical BiPlan is off unless config.contact_de asks for it. */
static int mft__contact_off(const mft_model *M, int k) { return k < 2 * M->N && k % 2 == 0 && !M->contact_de; }

/* Contact gap k (0..nlam-1) as a scalar with derivatives. */
static void mft__contact_gap(const mft_model *M, const double *q, int k, mft__sc *s)
{
    if (k < 2 * M->N) mft__module_w(M, q, k / 2, k % 2, s);
    else mft__connector_gap(M, q, k - 2 * M->N, s);
}

MFT__DEF mft_result mft_energies_eval(const mft_model *M, const mft_load *load, const double *x, mft_energies *e)
{
    int k;
    double eh, ec;
    if (!e) return MFT_ERR_ARG;
    if (mft__kin_bad(M, x, 0, 1) || mft__load_check(load, "", NULL) != MFT_OK) {
        e->helical = e->connector = e->contact = e->external = e->total = 0.0 * HUGE_VAL;
        return MFT_ERR_ARG;
    }
    mft__internal(M, x, NULL, NULL, &eh, &ec, NULL, 0, NULL);
    e->helical = eh;
    e->connector = ec;
    e->contact = 0.0;
    for (k = 0; k < M->nlam; ++k) {
        mft__sc s;
        if (mft__contact_off(M, k)) continue;
        mft__contact_gap(M, x, k, &s);
        e->contact -= x[M->nq + M->nmu + k] * s.v;
    }
    e->external = load ? -mft__external(M, load, x, NULL, NULL, 0) : 0.0;
    e->total = e->helical + e->connector + e->external;
    return MFT_OK;
}

/* ---- structured layout (docs/MODEL.md "structured solve") -------------
 * The unknowns are reordered module by module into blocks
 *   block m = [nu (m = 0, DISP only)] u_m phi1_m phi2_m S_m(2) T_m(2)
 *             mu_2m mu_2m+1 lam_2m lam_2m+1 [gamma_m lamc_m]
 * where S_m, T_m are auxiliary unknowns of the end-load coupling: with
 * w_{i,a} = dP/dq_a through chain factor i and u_{i,a} its left generator,
 * the cross Hessian of c.P between factors i < k is u_{i,a}.w_{k,b}, and
 *   S_i = S_{i+1} + sum_b w_{i,b} dx_b,   T_i = T_{i-1} + sum_b u_{i,b} dx_b
 * (S_N = 0, T_-1 = [dnu, 0]) turn the whole-chain coupling into terms between
 * neighbouring blocks. Every entry then lies within kl = ku = 19 of the
 * diagonal (only the first seven of a block couple backwards): a band LU
 * with partial pivoting solves it in O(N). */
typedef struct mft__blay {
    int          nx, ne, kl, ku, W, K, disp, nupos, bad;
    int         *perm;  /* (nx) unknown -> position in the extended system   */
    int         *aux;   /* (K) position of S_i; T_i follows at aux[i] + 2    */
    mft__factor *fac;   /* (K) chain factors at the current point            */
    double      *pre, *suf, *binv, *wv, *uv, *gt; /* K*9, K*3, K*4, K*8, K*8, nq */
} mft__blay;

static const int *mft__blay_perm(const mft__blay *L) { return L->perm; }
static void mft__badd(mft__blay *L, double *B, int pi, int pk, double v)
{
    int d = pk - pi;
    if (d < -L->kl || d > L->ku) { L->bad = 1; return; }
    B[(size_t)pi * (size_t)L->W + (size_t)(d + L->kl)] += v;
}

/* Modules and the size of the extended system from nx alone: nx = 9N - 2
 * (force control) or 9N - 1 (displacement control). */
static int mft__blay_dims(int nx, int *N, int *disp, int *ne, int *kl)
{
    int n = (nx + 2) / 9, d = (nx + 2) % 9;
    if (n < 1 || d > 1) return MFT_ERR_ARG;
    *N = n; *disp = d;
    *ne = nx + 4 * n;
    /* block m = [u phi1 phi2 S T | mu mu lam lam | gamma lamc]: only the
     * first seven couple to block m-1, so the farthest entry joins the first
     * of block m to the seventh of block m+1: 13 + 7 - 1 (one block: its size) */
    *kl = n > 1 ? 19 : 10 + d;
    return MFT_OK;
}

static size_t mft__blay_bytes(int nx)
{
    int N, d, ne, kl;
    if (mft__blay_dims(nx, &N, &d, &ne, &kl) != MFT_OK) return 0;
    return sizeof(mft__factor) * (size_t)N + sizeof(double) * ((size_t)N * 32 + (size_t)(4 * N)) +
           sizeof(int) * ((size_t)nx + (size_t)N) + 16;
}

/* Lay out the extended system of model M in mem (mft__blay_bytes(nx)). */
static int mft__blay_init(mft__blay *L, const mft_model *M, int control, void *mem)
{
    int N = M->N, nq = M->nq, nmu = M->nmu, m, pos = 0, d, ne, kl, n2;
    char *p = (char *)mem;
    L->nx = mft_model_nx(M, control);
    if (mft__blay_dims(L->nx, &n2, &d, &ne, &kl) != MFT_OK || n2 != N) return MFT_ERR_ARG;
    L->K = N; L->disp = d; L->ne = ne; L->kl = L->ku = kl; L->W = 2 * kl + kl + 1; L->bad = 0;
    L->fac = (mft__factor *)(void *)p; p += sizeof(mft__factor) * (size_t)N;
    L->pre = (double *)(void *)p; L->suf = L->pre + 9 * N; L->binv = L->suf + 3 * N;
    L->wv = L->binv + 4 * N; L->uv = L->wv + 8 * N; L->gt = L->uv + 8 * N;
    p += sizeof(double) * ((size_t)N * 32 + (size_t)(4 * N));
    L->perm = (int *)(void *)p; L->aux = L->perm + L->nx;
    L->nupos = -1;
    for (m = 0; m < N; ++m) {
        if (m == 0 && d) { L->nupos = pos; L->perm[L->nx - 1] = pos++; }
        L->perm[MFT__IU(m)] = pos++; L->perm[MFT__IP1(m)] = pos++; L->perm[MFT__IP2(m)] = pos++;
        L->aux[m] = pos; pos += 4;
        L->perm[nq + 2 * m] = pos++; L->perm[nq + 2 * m + 1] = pos++;
        L->perm[nq + nmu + 2 * m] = pos++; L->perm[nq + nmu + 2 * m + 1] = pos++;
        if (m + 1 < N) L->perm[MFT__IG(M, m)] = pos++;
        if (m + 1 < N) L->perm[nq + nmu + 2 * N + m] = pos++;
    }
    return pos == ne ? MFT_OK : MFT_ERR_ARG;
}

/* External work and the end-displacement constraint on the structured path:
 * r gets c.dP (c = [-Fz + nu, -Fs]) - M dtheta and, under DISP, the
 * constraint row; B (if not NULL) gets the within-factor Hessian, the S/T
 * couplings and the auxiliary rows. O(N). In three parts so that the
 * structured assembly can interleave the per-factor terms with the others:
 * mft__xb_pre (chain products, no output), mft__xb_factor (factor i: its
 * terms of r and B), mft__xb_moment (the end moment's terms of module m),
 * mft__xb_post (the constraint row). */
typedef struct mft__xb {
    int    trivial, disp;
    double cz, cs, Mo, P[2];
} mft__xb;

static void mft__xb_pre(const mft_model *M, const mft_load *ld_, const double *x, mft__blay *L, mft__xb *c)
{
    int K = M->N, i, a, l, nx = L->nx;
    double Fz = ld_ ? ld_->Fz : 0.0, Fs = ld_ ? ld_->Fs : 0.0, Pf[9];
    mft__factor *fac = L->fac;
    double *pre = L->pre, *suf = L->suf;
    memset(c, 0, sizeof *c);
    c->disp = L->disp;
    c->Mo = ld_ ? ld_->M : 0.0;
    c->trivial = !c->disp && Fz == 0.0 && Fs == 0.0 && c->Mo == 0.0;
    if (c->trivial) return;
    c->cz = -Fz + (c->disp ? x[nx - 1] : 0.0); c->cs = -Fs;
    for (i = 0; i + 1 < K; ++i) mft__chain_factor(M, x, i, &fac[i]);
    mft__end_factor(M, x, &fac[K - 1]);
    memset(pre, 0, sizeof(double) * 9);
    pre[0] = pre[4] = pre[8] = 1.0;
    for (i = 1; i < K; ++i) mft__mat3_mul(pre + 9 * (i - 1), fac[i - 1].F, pre + 9 * i);
    suf[3 * (K - 1)] = 0.0; suf[3 * (K - 1) + 1] = 0.0; suf[3 * (K - 1) + 2] = 1.0;
    for (i = K - 2; i >= 0; --i)
        for (l = 0; l < 3; ++l)
            suf[3 * i + l] = fac[i + 1].F[3 * l] * suf[3 * (i + 1)] + fac[i + 1].F[3 * l + 1] * suf[3 * (i + 1) + 1] +
                             fac[i + 1].F[3 * l + 2] * suf[3 * (i + 1) + 2];
    mft__mat3_mul(pre + 9 * (K - 1), fac[K - 1].F, Pf);
    c->P[0] = Pf[2]; c->P[1] = Pf[5];
    /* inverse of the linear part of pre_{i+1} (the frame after factor i) */
    for (i = 0; i + 1 < K; ++i) {
        const double *T = pre + 9 * (i + 1);
        double det = T[0] * T[4] - T[1] * T[3], *bi = L->binv + 4 * i;
        bi[0] = T[4] / det; bi[1] = -T[1] / det; bi[2] = -T[3] / det; bi[3] = T[0] / det;
    }
    for (i = 0; i < K; ++i) {
        const double *sf = suf + 3 * i;
        for (a = 0; a < fac[i].nv; ++a) {
            double A[9], *w = L->wv + 8 * i + 2 * a, *u = L->uv + 8 * i + 2 * a;
            mft__mat3_mul(pre + 9 * i, fac[i].dF[a], A);
            w[0] = A[0] * sf[0] + A[1] * sf[1] + A[2] * sf[2];
            w[1] = A[3] * sf[0] + A[4] * sf[1] + A[5] * sf[2];
            if (i + 1 < K) {
                /* u = (X binv)^T c, X = 2x2 linear part of pre_i dF_a */
                const double *bi = L->binv + 4 * i;
                double Y0 = A[0] * bi[0] + A[1] * bi[2], Y1 = A[0] * bi[1] + A[1] * bi[3];
                double Y2 = A[3] * bi[0] + A[4] * bi[2], Y3 = A[3] * bi[1] + A[4] * bi[3];
                u[0] = c->cz * Y0 + c->cs * Y2;
                u[1] = c->cz * Y1 + c->cs * Y3;
            } else u[0] = u[1] = 0.0;
        }
    }
    if (c->Mo != 0.0) (void)mft__end_slope(M, x, L->gt);
}

static void mft__xb_factor(const mft__xb *c, double *r, mft__blay *L, double *B, int i)
{
    const mft__factor *fac = L->fac;
    const double *sf = L->suf + 3 * i;
    int a, b, l, si = L->aux[i], ti = L->aux[i] + 2, K = L->K;
    if (c->trivial) {
        if (B) for (l = 0; l < 4; ++l) mft__badd(L, B, L->aux[i] + l, L->aux[i] + l, 1.0);
        return;
    }
    for (a = 0; a < fac[i].nv; ++a) {
        const double *w = L->wv + 8 * i + 2 * a;
        r[fac[i].idx[a]] += c->cz * w[0] + c->cs * w[1];
    }
    if (!B) return;
    for (a = 0; a < fac[i].nv; ++a) {
        const double *wa = L->wv + 8 * i + 2 * a, *ua = L->uv + 8 * i + 2 * a;
        int pa = L->perm[fac[i].idx[a]];
        for (b = 0; b < fac[i].nv; ++b) {
            const double *wb = L->wv + 8 * i + 2 * b, *ub = L->uv + 8 * i + 2 * b;
            double Bm[9], v0, v1;
            mft__mat3_mul(L->pre + 9 * i, fac[i].d2F[a][b], Bm);
            v0 = Bm[0] * sf[0] + Bm[1] * sf[1] + Bm[2] * sf[2];
            v1 = Bm[3] * sf[0] + Bm[4] * sf[1] + Bm[5] * sf[2];
            mft__badd(L, B, pa, L->perm[fac[i].idx[b]],
                      c->cz * v0 + c->cs * v1 - (wa[0] * ub[0] + wa[1] * ub[1] + ua[0] * wb[0] + ua[1] * wb[1]));
        }
        for (l = 0; l < 2; ++l) {
            mft__badd(L, B, pa, si + l, ua[l]);
            mft__badd(L, B, pa, ti + l, wa[l]);
            mft__badd(L, B, si + l, pa, -wa[l]);
            mft__badd(L, B, ti + l, pa, -ua[l]);
        }
    }
    for (l = 0; l < 2; ++l) {
        mft__badd(L, B, si + l, si + l, 1.0);
        mft__badd(L, B, ti + l, ti + l, 1.0);
        if (i + 1 < K) mft__badd(L, B, si + l, L->aux[i + 1] + l, -1.0);
        if (i > 0) mft__badd(L, B, ti + l, L->aux[i - 1] + 2 + l, -1.0);
    }
    if (i == 0 && c->disp) mft__badd(L, B, ti, L->nupos, -1.0);
}

/* - M dtheta/dq on the coordinates of module m (u, phi1, phi2, gamma_m) */
static void mft__xb_moment(const mft_model *M, const mft__xb *c, double *r, const mft__blay *L, int m)
{
    int k;
    if (c->trivial || c->Mo == 0.0) return;
    for (k = 0; k < 3; ++k) r[3 * m + k] -= c->Mo * L->gt[3 * m + k];
    if (m + 1 < M->N) r[MFT__IG(M, m)] -= c->Mo * L->gt[MFT__IG(M, m)];
}

static void mft__xb_post(const mft_model *M, const mft_load *ld_, const mft__xb *c, double *r, mft__blay *L, double *B)
{
    if (c->trivial || !c->disp) return;
    {
        double P0[2];
        mft__end_ref(M, P0);
        r[L->nx - 1] = c->P[0] - P0[0] - ld_->uz;
    }
    if (B) mft__badd(L, B, L->nupos, L->aux[0], 1.0);
}

/* displacement constraints g_C, g_F (S6) of module m */
static void mft__asm_gcons(const mft_model *M, const double *x, int m, double *r, const mft__jsink *J, int on)
{
    int k, i;
    for (k = 0; k < 2; ++k) {
        mft__sc g;
        int row = M->nq + 2 * m + k;
        double mu = x[row];
        if (k == 1 && M->kin == MFT_KIN_FREE_ENDS) { r[row] = mu; if (on) mft__jadd(J, row, row, 1.0); continue; }
        mft__module_g(M, x, m, k, &g);
        r[row] = g.v;
        mft__acc_g(r, &g, mu);
        if (on) {
            for (i = 0; i < g.n; ++i) { mft__jadd(J, row, g.idx[i], g.g[i]); mft__jadd(J, g.idx[i], row, g.g[i]); }
            mft__jacc_h2(J, &g, mu);
        }
    }
}

/* contact k (S2, S7): -lambda w in the Lagrangian, its SFB row; gap: its
 * gap if already computed (else NULL) */
static void mft__asm_contact(const mft_model *M, const double *x, int k, double *r, const mft__jsink *J, int on,
                             const mft__sc *gap)
{
    mft__sc wl;
    const mft__sc *w = gap ? gap : &wl;
    int row = M->nq + M->nmu + k, i;
    double lam = x[row], dw, dl;
    if (mft__contact_off(M, k)) { r[row] = lam; if (on) mft__jadd(J, row, row, 1.0); return; }
    if (!gap) mft__contact_gap(M, x, k, &wl);
    r[row] = mft__sfb(w->v, lam, M->eps, &dw, &dl);
    mft__acc_g(r, w, -lam);
    if (on) {
        for (i = 0; i < w->n; ++i) { mft__jadd(J, row, w->idx[i], dw * w->g[i]); mft__jadd(J, w->idx[i], row, -w->g[i]); }
        mft__jadd(J, row, row, dl);
        mft__jacc_h2(J, w, -lam);
    }
}

/* The structured assembly in one pass over the band. Its terms are those
 * of the dense path in the same order for every entry: each kind of term
 * (zeroing the rows of block m, helical strip m, connector j, end-load
 * factor i, end moment, constraints, module contacts, connector contacts)
 * runs over its index in increasing order, kind p lagging MFT__ASM_LAG
 * indices behind kind p - 1. A term of index i touches the blocks i - 1 ..
 * i + 1 only, so with a lag of 3 every entry still receives the kinds in
 * that order, while the rows being written stay a few blocks wide (in
 * cache) instead of one pass over the whole band per kind. */
#define MFT__ASM_LAG 3
/* connector j's gap, made with its energy term, waits 5 lags for its
 * contact term: a ring of this many slots holds the ones in flight */
#define MFT__GAP_RING (6 * MFT__ASM_LAG)
/* the dense path keeps the gaps of its first connectors (a bounded stack
 * array whatever MFT_MAX_MODULES is); further ones are computed again */
#define MFT__GAP_DENSE 32
static void mft__assemble_band(const mft_model *M, const mft_load *load, const double *x, double *r,
                               const mft__jsink *J)
{
    mft__blay *L = J->L;
    mft__xb c;
    int N = M->N, s, nconn = M->nlam - 2 * N, last = N + 7 * MFT__ASM_LAG, on = J->B != NULL;
    double eh = 0.0, ec = 0.0;
    mft__sc gaps[MFT__GAP_RING], ws[2 * MFT__GAP_RING]; /* ws: module w0, wa, made with the helical term */
    mft__xb_pre(M, load, x, L, &c);
    for (s = 0; s < last; ++s) {
        int i = s;
        if (J->B && i < N) {
            int b0 = i == 0 ? 0 : L->aux[i] - 3, b1 = i + 1 < N ? L->aux[i + 1] - 3 : L->ne;
            memset(J->B + (size_t)b0 * (size_t)L->W, 0, sizeof(double) * (size_t)(b1 - b0) * (size_t)L->W);
        }
        if ((i -= MFT__ASM_LAG) >= 0 && i < N) mft__asm_helical(M, x, i, r, J, &eh, &ws[2 * (i % MFT__GAP_RING)]);
        if ((i -= MFT__ASM_LAG) >= 0 && i + 1 < N) mft__asm_connector(M, x, i, r, J, &ec, &gaps[i % MFT__GAP_RING]);
        if ((i -= MFT__ASM_LAG) >= 0 && i < N) mft__xb_factor(&c, r, L, J->B, i);
        if ((i -= MFT__ASM_LAG) >= 0 && i < N) mft__xb_moment(M, &c, r, L, i);
        if ((i -= MFT__ASM_LAG) >= 0 && i < N) mft__asm_gcons(M, x, i, r, J, on);
        if ((i -= MFT__ASM_LAG) >= 0 && i < N) {
            mft__asm_contact(M, x, 2 * i, r, J, on, &ws[2 * (i % MFT__GAP_RING)]);
            mft__asm_contact(M, x, 2 * i + 1, r, J, on, &ws[2 * (i % MFT__GAP_RING) + 1]);
        }
        if ((i -= MFT__ASM_LAG) >= 0 && i < nconn) mft__asm_contact(M, x, 2 * N + i, r, J, on, &gaps[i % MFT__GAP_RING]);
    }
    mft__xb_post(M, load, &c, r, L, J->B);
}

/* The residual and its Jacobian into a sink (dense, band, or none). On the
 * structured path (J->L set) mft__assemble_band; the dense path is
 * unchanged. */
static int mft__residual_gen(const mft_model *M, const mft_load *load, const double *x, double *r,
                             const mft__jsink *J)
{
    int nq, disp, n, i, m, k, on = mft__jon(J);
    double eh, ec;
    mft__sc gaps[MFT__GAP_DENSE]; /* the dense path's connector gaps (sections 6, 7) */
    mft__sc ws[2 * MFT__GAP_DENSE + 2]; /* ... and module elongations w0, wa (sections 5, 7) */
    int ng;
    if (!M || !x || !r || (load && load->control != MFT_CONTROL_FORCE && load->control != MFT_CONTROL_DISP))
        return MFT_ERR_ARG;
    nq = M->nq; disp = load && load->control == MFT_CONTROL_DISP;
    n = nq + M->nmu + M->nlam + (disp ? 1 : 0);
    for (i = 0; i < n; ++i) if (!mft__finite(x[i])) return MFT_ERR_NONFINITE;
    memset(r, 0, sizeof(double) * (size_t)n);
    if (J->L) {
        J->L->bad = 0;
        mft__assemble_band(M, load, x, r, J);
    } else {
        if (J->H) memset(J->H, 0, sizeof(double) * (size_t)n * (size_t)n);
        /* dPi/dq and d2Pi/dq2 straight into the first nq rows of r and J */
        ng = M->N - 1 < MFT__GAP_DENSE ? M->N - 1 : MFT__GAP_DENSE;
        mft__internal(M, x, r, J, &eh, &ec, gaps, ng, ws);
        (void)mft__external(M, load, x, r, J->H, n);
        for (m = 0; m < M->N; ++m) mft__asm_gcons(M, x, m, r, J, on);
        for (k = 0; k < M->nlam; ++k) {
            const mft__sc *pre = NULL;
            if (k < 2 * M->N) { if (k / 2 <= ng) pre = &ws[k]; }
            else if (k - 2 * M->N < ng) pre = &gaps[k - 2 * M->N];
            mft__asm_contact(M, x, k, r, J, on, pre);
        }
    }
    /* prescribed axial end displacement: nu (Pz - P0z - uz) (dense path;
     * the structured path did it in mft__xb_post) */
    if (disp && !J->L) {
        double P[2], P0[2], gz[4 * MFT_MAX_MODULES];
        int row = n - 1;
        double nu = x[row];
        mft__chain_end(M, x, P, gz, NULL, J->H, n, nu, 0.0);
        mft__end_ref(M, P0);
        r[row] = P[0] - P0[0] - load->uz;
        for (i = 0; i < nq; ++i) {
            r[i] += nu * gz[i];
            if (J->H) { J->H[row * n + i] += gz[i]; J->H[i * n + row] += gz[i]; }
        }
    }
    for (i = 0; i < n; ++i) if (!mft__finite(r[i])) return MFT_ERR_NONFINITE;
    if (J->L && J->L->bad) return MFT_ERR_ARG; /* an entry outside the band: layout and chain disagree */
    return MFT_OK;
}

MFT__DEF mft_result mft_residual(const mft_model *M, const mft_load *load, const double *x, double *r, double *J)
{
    mft__jsink s;
    if (!M) return MFT_ERR_ARG;
    s.H = J; s.ld = mft_model_nx(M, load && load->control == MFT_CONTROL_DISP ? MFT_CONTROL_DISP : MFT_CONTROL_FORCE);
    s.L = NULL; s.B = NULL;
    return (mft_result)(mft__residual_gen(M, load, x, r, &s));
}

/* 10 >>linalg */
/* largest n of the dense kernels: n*n must fit an int */
#define MFT__DENSE_MAX 46340
/* Dense LU with partial pivoting in place (multipliers below the diagonal,
 * piv[k] the row swapped with k), then the solve with it; mft_lu_solve is
 * the two in a row (the same operations as one interleaved pass).
 * lists (NULL, or n*n + 2n ints): where the factors are not zero, so that
 * factor and solve pass over those entries only (a Jacobian is mostly
 * zeros): lists[k] is the start of step k's record, [nu, the columns j > k
 * of row k of U that are not zero, nl, the rows i > k of column k of L that
 * are not zero]. The entries skipped are zeros, so the numbers are those of
 * the plain loops (up to the sign of a zero). */
/* index of the lowest set bit of v (v != 0) */
static int mft__ctz64(unsigned long long v)
{
#if defined(__GNUC__) || defined(__clang__)
    return __builtin_ctzll(v);
#else
    int n = 0;
    while (!(v & 1ULL)) { v >>= 1; ++n; }
    return n;
#endif
}
#define MFT__BIT(i) (1ULL << (i))

/* bit j set where a[j] != 0 (n <= 64, a NaN counts as non-zero), without a
 * branch per entry; two entries per compare where SSE2 is there */
#if !defined(MFT_NO_SSE2) && (defined(__SSE2__) || defined(_M_X64))
#include <emmintrin.h>
#define MFT__SSE2 1
#endif
static unsigned long long mft__nz_mask(const double *a, int n)
{
    unsigned long long m = 0ULL;
    int j = 0;
#ifdef MFT__SSE2
    const __m128d z = _mm_setzero_pd();
    for (; j + 2 <= n; j += 2) m |= (unsigned long long)_mm_movemask_pd(_mm_cmpneq_pd(_mm_loadu_pd(a + j), z)) << j;
#endif
    for (; j < n; ++j) m |= (unsigned long long)(a[j] != 0.0) << j;
    return m;
}

/* mft__lu_factor_amax with lists for n <= 64: the same steps (pivot, swaps,
 * multipliers, updates, in the same order, hence the same numbers), but the
 * searches run over the bits of each row's and column's pattern (a superset
 * of its non-zeros, kept up to date through the row interchanges and the
 * fill) instead of over all n entries. rows (NULL: taken from A): the
 * pattern of each row of A on entry (bit j: A(i, j) may be non-zero). */
static int mft__lu_factor_bits(int n, double *A, int *piv, double amax, int *lists, const unsigned long long *rows)
{
    unsigned long long row[64], col[64], m;
    int i, j, k, t, pos = n;
    for (j = 0; j < n; ++j) col[j] = 0ULL;
    for (i = 0; i < n; ++i) {
        row[i] = rows ? rows[i] : mft__nz_mask(A + (size_t)i * n, n);
        for (m = row[i]; m; m &= m - 1) col[mft__ctz64(m)] |= MFT__BIT(i);
    }
    for (k = 0; k < n; ++k) {
        unsigned long long ge = ~0ULL << k, gt = k + 1 < 64 ? ~0ULL << (k + 1) : 0ULL, jm = 0ULL;
        int p = k, nj = 0, nl = 0, *ju = lists + pos + 1, *il;
        double best = fabs(A[(size_t)k * n + k]), *rk = A + (size_t)k * n;
        lists[k] = pos;
        for (m = col[k] & gt; m; m &= m - 1) {
            double v = fabs(A[(size_t)mft__ctz64(m) * n + k]);
            if (v > best) { best = v; p = mft__ctz64(m); }
        }
        piv[k] = p;
        if (!(best > 1e-14 * amax)) return MFT_ERR_SINGULAR;
        if (p != k) { /* columns >= k of rows k and p, and their patterns */
            double *ap = A + (size_t)p * n;
            unsigned long long rk_ = row[k], rp_ = row[p];
            for (m = (rk_ | rp_) & ge; m; m &= m - 1) { double t2; j = mft__ctz64(m); t2 = rk[j]; rk[j] = ap[j]; ap[j] = t2; }
            for (m = (rk_ ^ rp_) & ge; m; m &= m - 1) col[mft__ctz64(m)] ^= MFT__BIT(k) | MFT__BIT(p);
            row[k] = (rk_ & ~ge) | (rp_ & ge);
            row[p] = (rp_ & ~ge) | (rk_ & ge);
        }
        for (m = row[k] & gt; m; m &= m - 1) {
            j = mft__ctz64(m);
            if (rk[j] != 0.0) { ju[nj++] = j; jm |= MFT__BIT(j); }
        }
        ju[-1] = nj;
        il = ju + nj + 1;
        for (m = col[k] & gt; m; m &= m - 1) {
            double *ai, f;
            unsigned long long fill;
            i = mft__ctz64(m);
            ai = A + (size_t)i * n;
            if (ai[k] == 0.0) continue;
            f = ai[k] / rk[k];
            if (f == 0.0) { ai[k] = 0.0; continue; }
            ai[k] = f;
            il[nl++] = i;
            for (t = 0; t < nj; ++t) ai[ju[t]] -= f * rk[ju[t]];
            fill = jm & ~row[i];
            row[i] |= fill;
            for (; fill; fill &= fill - 1) col[mft__ctz64(fill)] |= MFT__BIT(i);
        }
        il[-1] = nl;
        pos += 2 + nj + nl;
    }
    return MFT_OK;
}

static int mft__lu_factor_amax(int n, double *A, int *piv, double amax, int *lists)
{
    int i, j, k, t, pos = n;
    if (lists && n <= 64) return mft__lu_factor_bits(n, A, piv, amax, lists, NULL);
    for (k = 0; k < n; ++k) {
        int p = k, nj = 0, nl = 0, *ju = NULL, *il = NULL;
        double best = fabs(A[k * n + k]), akk = A[k * n + k];
        const double *rk = A + (size_t)k * n;
        if (lists) {
            lists[k] = pos; ju = lists + pos + 1;
            /* the pivot search lists the rows with a non-zero in column k */
            il = ju + (n - 1 - k) + 1;
            for (i = k + 1; i < n; ++i) {
                double v = A[i * n + k];
                if (v != 0.0) { il[nl++] = i; if (fabs(v) > best) { best = fabs(v); p = i; } }
            }
        } else
            for (i = k + 1; i < n; ++i) if (fabs(A[i * n + k]) > best) { best = fabs(A[i * n + k]); p = i; }
        piv[k] = p;
        if (!(best > 1e-14 * amax)) return MFT_ERR_SINGULAR;
        /* columns >= k only: the multipliers of earlier columns stay with
         * the step that made them (mft__lu_apply replays the steps in order) */
        if (p != k)
            for (j = k; j < n; ++j) { double t2 = A[k * n + j]; A[k * n + j] = A[p * n + j]; A[p * n + j] = t2; }
        if (!lists) {
            for (i = k + 1; i < n; ++i) {
                double *ai = A + (size_t)i * n, f = ai[k] / rk[k];
                if (f == 0.0) { ai[k] = 0.0; continue; }
                ai[k] = f;
                for (j = k + 1; j < n; ++j) ai[j] -= f * rk[j];
            }
            continue;
        }
        for (j = k + 1; j < n; ++j) if (rk[j] != 0.0) ju[nj++] = j;
        ju[-1] = nj;
        /* row p now holds the old row k: it stays listed if that had a
         * non-zero in column k */
        il = ju + nj + 1;
        {
            int *src = ju + (n - 1 - k) + 1, m = 0;
            for (t = 0; t < nl; ++t) {
                double *ai, f;
                i = src[t];
                if (i == p && p != k && akk == 0.0) continue;
                ai = A + (size_t)i * n;
                f = ai[k] / rk[k];
                if (f == 0.0) { ai[k] = 0.0; continue; }
                ai[k] = f;
                il[m++] = i;
                for (j = 0; j < nj; ++j) ai[ju[j]] -= f * rk[ju[j]];
            }
            il[-1] = m;
            pos += 2 + nj + m;
        }
    }
    return MFT_OK;
}
static void mft__lu_apply(int n, const double *A, const int *piv, double *b, const int *lists)
{
    int i, j, k, t;
    for (k = 0; k < n; ++k) {
        if (piv[k] != k) { double t2 = b[k]; b[k] = b[piv[k]]; b[piv[k]] = t2; }
        if (lists) {
            const int *ju = lists + lists[k] + 1, *il = ju + ju[-1] + 1;
            for (t = 0; t < il[-1]; ++t) b[il[t]] -= A[il[t] * n + k] * b[k];
            continue;
        }
        for (i = k + 1; i < n; ++i) {
            double f = A[i * n + k];
            if (f == 0.0) continue;
            b[i] -= f * b[k];
        }
    }
    for (i = n - 1; i >= 0; --i) {
        double s = b[i];
        if (lists) {
            const int *ju = lists + lists[i] + 1;
            for (t = 0; t < ju[-1]; ++t) s -= A[i * n + ju[t]] * b[ju[t]];
        } else
            for (j = i + 1; j < n; ++j) s -= A[i * n + j] * b[j];
        b[i] = s / A[i * n + i];
    }
}
/* up to this n mft_lu_solve keeps the factors' lists on the stack */
#define MFT__LU_LIST_N 64
MFT__DEF mft_result mft_lu_solve(int n, double *A, double *b, int *piv)
{
    int st, i, lists[MFT__LU_LIST_N * MFT__LU_LIST_N + 2 * MFT__LU_LIST_N], *ls = n <= MFT__LU_LIST_N ? lists : NULL;
    double amax = 0.0;
    if (n < 0 || n > MFT__DENSE_MAX || (n > 0 && (!A || !b || !piv))) return MFT_ERR_ARG;
    for (i = 0; i < n * n; ++i) if (fabs(A[i]) > amax) amax = fabs(A[i]);
    st = mft__lu_factor_amax(n, A, piv, amax, ls);
    if (st != MFT_OK) return (mft_result)st;
    mft__lu_apply(n, A, piv, b, ls);
    return MFT_OK;
}

/* Band LU with partial pivoting, row-major band storage: entry (i, j) at
 * B[i*W + j - i + kl] for j in [i - kl, i + kl + ku] (W = 2 kl + ku + 1; the
 * extra kl columns take the fill of the row interchanges, as in LAPACK's
 * gbtrf). The multipliers of column k stay where A(i, k) was. One column
 * per call (mft__band_factor runs them behind the equilibration, in one
 * pass over the band); returns the pivot's magnitude (the singularity test
 * is the caller's). Only the columns where the pivot row is not zero are
 * updated (a Jacobian is mostly zeros): the numbers of the plain loops. */
static double mft__band_lu_col(int ne, int kl, int ku, int W, double *B, int *piv, int k)
{
    int p = k, i, j, t, nj = 0, jl[128], ilast = k + kl < ne - 1 ? k + kl : ne - 1,
        jlast = k + kl + ku < ne - 1 ? k + kl + ku : ne - 1;
    double best = fabs(B[(size_t)k * W + kl]), piv_v;
    const double *rk;
    for (i = k + 1; i <= ilast; ++i) {
        double v = fabs(B[(size_t)i * W + (k - i + kl)]);
        if (v > best) { best = v; p = i; }
    }
    piv[k] = p;
    if (p != k) {
        double *r1 = B + (size_t)k * W + kl - k, *r2 = B + (size_t)p * W + kl - p;
        for (j = k; j <= jlast; ++j) { double t2 = r1[j]; r1[j] = r2[j]; r2[j] = t2; }
    }
    rk = B + (size_t)k * W + kl - k;
    piv_v = rk[k];
    if (jlast - k <= 128) { for (j = k + 1; j <= jlast; ++j) if (rk[j] != 0.0) jl[nj++] = j; }
    else nj = -1;
    for (i = k + 1; i <= ilast; ++i) {
        double *ri = B + (size_t)i * W + kl - i, f = ri[k] / piv_v;
        if (f == 0.0) continue;
        ri[k] = f;
        if (nj >= 0) for (t = 0; t < nj; ++t) ri[jl[t]] -= f * rk[jl[t]];
        else for (j = k + 1; j <= jlast; ++j) ri[j] -= f * rk[j];
    }
    return best;
}
static void mft__band_solve(int ne, int kl, int ku, int W, const double *B, const int *piv, double *b)
{
    int k, i, j;
    for (k = 0; k < ne; ++k) {
        int ilast = k + kl < ne - 1 ? k + kl : ne - 1;
        if (piv[k] != k) { double t = b[k]; b[k] = b[piv[k]]; b[piv[k]] = t; }
        if (b[k] != 0.0)
            for (i = k + 1; i <= ilast; ++i) b[i] -= B[(size_t)i * W + (k - i + kl)] * b[k];
    }
    for (i = ne - 1; i >= 0; --i) {
        const double *ri = B + (size_t)i * W + kl - i;
        int jlast = i + kl + ku < ne - 1 ? i + kl + ku : ne - 1;
        double s = b[i];
        for (j = i + 1; j <= jlast; ++j) s -= ri[j] * b[j];
        b[i] = s / ri[i];
    }
}

/* In-place Cholesky of the symmetric A (n x n, row-major, lower triangle
 * read and overwritten by L): 1, or 0 where a pivot is not positive (a
 * NaN too). The one factorization of the solver below and of the
 * stability section's definiteness test. */
static int mft__chol_factor(int n, double *A)
{
    int i, j, k;
    for (j = 0; j < n; ++j) {
        double d = A[j * n + j];
        for (k = 0; k < j; ++k) d -= A[j * n + k] * A[j * n + k];
        if (!(d > 0.0)) return 0;
        d = sqrt(d);
        A[j * n + j] = d;
        for (i = j + 1; i < n; ++i) {
            double s = A[i * n + j];
            for (k = 0; k < j; ++k) s -= A[i * n + k] * A[j * n + k];
            A[i * n + j] = s / d;
        }
    }
    return 1;
}

MFT__DEF mft_result mft_cholesky_solve(int n, double *A, double *b)
{
    int i, k;
    if (n < 0 || n > MFT__DENSE_MAX || (n > 0 && (!A || !b))) return MFT_ERR_ARG;
    if (!mft__chol_factor(n, A)) return MFT_ERR_SINGULAR;
    for (i = 0; i < n; ++i) {
        double s = b[i];
        for (k = 0; k < i; ++k) s -= A[i * n + k] * b[k];
        b[i] = s / A[i * n + i];
    }
    for (i = n - 1; i >= 0; --i) {
        double s = b[i];
        for (k = i + 1; k < n; ++k) s -= A[k * n + i] * b[k];
        b[i] = s / A[i * n + i];
    }
    return MFT_OK;
}

/* Householder reduction of the symmetric A (row-major, both triangles used
 * through their mean) to tridiagonal form: d (n) the diagonal; the
 * subdiagonal T[k+1][k] is left in A[k][k+1]; reflector k (k = 0..n-3) in
 * column k below the diagonal, its 2/(v.v) in A[k][k]. */
static void mft__tridiag(int n, double *A, double *d)
{
    int i, j, k;
    for (i = 0; i < n; ++i)
        for (j = i + 1; j < n; ++j) { double m = 0.5 * (A[i * n + j] + A[j * n + i]); A[i * n + j] = A[j * n + i] = m; }
    for (k = 0; k + 2 < n; ++k) {
        double sig = 0.0, x0 = A[(k + 1) * n + k], alpha, beta, kk = 0.0;
        for (i = k + 2; i < n; ++i) sig += A[i * n + k] * A[i * n + k];
        d[k] = A[k * n + k];
        if (sig == 0.0) { A[k * n + k] = 0.0; A[k * n + k + 1] = x0; continue; }
        alpha = x0 >= 0.0 ? -sqrt(x0 * x0 + sig) : sqrt(x0 * x0 + sig);
        A[(k + 1) * n + k] = x0 - alpha;                 /* v in column k */
        beta = 2.0 / ((x0 - alpha) * (x0 - alpha) + sig);
        /* w = beta B v into row k (free past the diagonal), then q = w - (beta/2)(w.v) v */
        for (i = k + 1; i < n; ++i) {
            double s = 0.0;
            for (j = k + 1; j < n; ++j) s += A[i * n + j] * A[j * n + k];
            A[k * n + i] = beta * s;
            kk += A[k * n + i] * A[i * n + k];
        }
        kk *= 0.5 * beta;
        for (i = k + 1; i < n; ++i) A[k * n + i] -= kk * A[i * n + k];
        for (i = k + 1; i < n; ++i)
            for (j = k + 1; j < n; ++j) A[i * n + j] -= A[i * n + k] * A[k * n + j] + A[k * n + i] * A[j * n + k];
        A[k * n + k] = beta;
        A[k * n + k + 1] = alpha;
    }
    if (n >= 2) d[n - 2] = A[(n - 2) * n + n - 2];
    d[n - 1] = A[(n - 1) * n + n - 1];
}

/* V = H_0 H_1 ... H_{n-3} from the reflectors mft__tridiag left in A. */
static void mft__tridiag_q(int n, const double *A, double *V)
{
    int i, j, k;
    for (i = 0; i < n * n; ++i) V[i] = 0.0;
    for (i = 0; i < n; ++i) V[i * n + i] = 1.0;
    for (k = n - 3; k >= 0; --k) {
        double beta = A[k * n + k];
        if (beta == 0.0) continue;
        for (j = k + 1; j < n; ++j) {
            double s = 0.0;
            for (i = k + 1; i < n; ++i) s += A[i * n + k] * V[i * n + j];
            s *= beta;
            for (i = k + 1; i < n; ++i) V[i * n + j] -= s * A[i * n + k];
        }
    }
}

/* sqrt(a^2 + b^2) without overflow (libm's hypot is several times slower). */
static double mft__hypot(double a, double b)
{
    double x = fabs(a), y = fabs(b), t;
    if (x < y) { t = x; x = y; y = t; }
    if (x == 0.0) return 0.0;
    t = y / x;
    return x * sqrt(1.0 + t * t);
}

/* Implicit QL with Wilkinson-type shifts on the tridiagonal (d, e), e[i] =
 * T[i+1][i], e[n-1] = 0; rotations applied to the columns of V (may be
 * NULL). Returns MFT_ERR_NOT_CONVERGED past 60 sweeps on one eigenvalue. */
static int mft__tridiag_ql(int n, double *d, double *e, double *V)
{
    int l, m, i, k, it;
    for (l = 0; l < n; ++l) {
        for (it = 0;; ++it) {
            double g, r, s, c, p;
            for (m = l; m + 1 < n; ++m) {
                double dd = fabs(d[m]) + fabs(d[m + 1]);
                if (fabs(e[m]) <= 2.220446049250313e-16 * dd || fabs(e[m]) < 1e-300) break;
            }
            if (m == l) break;
            if (it == 60) return MFT_ERR_NOT_CONVERGED;
            g = (d[l + 1] - d[l]) / (2.0 * e[l]);
            r = mft__hypot(g, 1.0);
            g = d[m] - d[l] + e[l] / (g + (g >= 0.0 ? r : -r));
            s = c = 1.0; p = 0.0;
            for (i = m - 1; i >= l; --i) {
                double f = s * e[i], b = c * e[i];
                r = mft__hypot(f, g);
                e[i + 1] = r;
                if (r == 0.0) { d[i + 1] -= p; e[m] = 0.0; break; }
                s = f / r; c = g / r;
                g = d[i + 1] - p;
                r = (d[i] - g) * s + 2.0 * c * b;
                p = s * r;
                d[i + 1] = g + p;
                g = c * r - b;
                if (V)
                    for (k = 0; k < n; ++k) {
                        double vi = V[k * n + i], vj = V[k * n + i + 1];
                        V[k * n + i + 1] = s * vi + c * vj;
                        V[k * n + i] = c * vi - s * vj;
                    }
            }
            if (r == 0.0 && i >= l) continue;
            d[l] -= p; e[l] = g; e[m] = 0.0;
        }
    }
    return MFT_OK;
}

MFT__DEF mft_result mft_sym_eig(int n, double *A, double *eig, double *V)
{
    int i, j, k, st;
    double *e;
    if (n <= 0 || n > MFT__DENSE_MAX || !A || !eig) return MFT_ERR_ARG;
    mft__tridiag(n, A, eig);
    if (V) mft__tridiag_q(n, A, V);
    e = A + (size_t)n * (size_t)(n - 1); /* the last row: past every A[k][k+1] read */
    for (k = 0; k + 1 < n; ++k) e[k] = A[k * n + k + 1];
    e[n - 1] = 0.0;
    st = mft__tridiag_ql(n, eig, e, V);
    /* sort ascending (with vectors) */
    for (i = 0; i < n; ++i) {
        int b = i;
        for (j = i + 1; j < n; ++j) if (eig[j] < eig[b]) b = j;
        if (b != i) {
            double t = eig[i]; eig[i] = eig[b]; eig[b] = t;
            if (V) for (k = 0; k < n; ++k) { t = V[k * n + i]; V[k * n + i] = V[k * n + b]; V[k * n + b] = t; }
        }
    }
    return (mft_result)st;
}

#ifdef MFT_USE_LAPACKE
#include <lapacke.h>
#endif

/* 11 >>newton */
/* The one place where Newton options are resolved (docs/RELIABILITY.md):
 * zero = default, anything else outside its range is an error naming the
 * field. `pre` prefixes the field name ("opts.newton." etc.). */
static int mft__newton_resolve(mft_newton_opts *o, const char *pre, char *msg)
{
    if (o->solver < MFT_SOLVER_LU || o->solver > MFT_SOLVER_DENSE_LU)
        return mft__fail(msg, MFT_ERR_ARG, "%ssolver = %d: must be MFT_SOLVER_LU, _GN_CHOLESKY, _LAPACK_LU, _LAPACK_CHOL, _STRUCTURED or _DENSE_LU (0..5)", pre, o->solver);
#ifndef MFT_USE_LAPACKE
    if (o->solver == MFT_SOLVER_LAPACK_LU || o->solver == MFT_SOLVER_LAPACK_CHOL)
        return mft__fail(msg, MFT_ERR_UNSUPPORTED, "%ssolver = %d is a LAPACKE back end: define MFT_USE_LAPACKE and link -llapacke", pre, o->solver);
#endif
    if (o->max_iter < 0 || o->max_iter > MFT_NEWTON_MAX_ITER)
        return mft__fail(msg, MFT_ERR_ARG, "%smax_iter = %d: must lie in 0..%d (0 = default)", pre, o->max_iter, MFT_NEWTON_MAX_ITER);
    if (!mft__in(o->tol_res, 0.0, 1e300)) return mft__fail(msg, MFT_ERR_ARG, "%stol_res must be finite and >= 0 (0 = default)", pre);
    if (!mft__in(o->tol_step, 0.0, 1e300)) return mft__fail(msg, MFT_ERR_ARG, "%stol_step must be finite and >= 0 (0 = default)", pre);
    if (!mft__in(o->lm, 0.0, 1e300)) return mft__fail(msg, MFT_ERR_ARG, "%slm must be finite and >= 0 (0 = default)", pre);
    if (o->relax != 0 && o->relax != 1) return mft__fail(msg, MFT_ERR_ARG, "%srelax = %d: must be 0 or 1", pre, o->relax);
    if (o->no_fallback != 0 && o->no_fallback != 1)
        return mft__fail(msg, MFT_ERR_ARG, "%sno_fallback = %d: must be 0 or 1", pre, o->no_fallback);
    if (o->max_iter == 0) o->max_iter = 60;
    if (o->tol_res == 0.0) o->tol_res = 1e-9;
    if (o->tol_step == 0.0) o->tol_step = 1e-9;
    if (o->lm == 0.0) o->lm = 1e-12;
    return MFT_OK;
}

MFT__DEF mft_result mft_newton_opts_resolve(const mft_newton_opts *in, mft_newton_opts *out, char *msg)
{
    mft_newton_opts o;
    int st;
    if (msg) msg[0] = 0;
    if (!out) return mft__fail(msg, MFT_ERR_ARG, "mft_newton_opts_resolve: out is NULL");
    if (in) o = *in; else memset(&o, 0, sizeof o);
    st = mft__newton_resolve(&o, "newton.", msg);
    if (st != MFT_OK) return (mft_result)st;
    *out = o;
    return MFT_OK;
}

MFT__DEF mft_newton_opts mft_newton_opts_default(void)
{
    mft_newton_opts o;
    memset(&o, 0, sizeof o);
    (void)mft__newton_resolve(&o, "", NULL);
    return o;
}

/* The structured path is taken from this many modules up (MFT_SOLVER_LU);
 * measured by bench/bench_step.c (README, speed). */
#ifndef MFT_STRUCTURED_MIN_N
#define MFT_STRUCTURED_MIN_N 8
#endif
/* Above this many modules mft_newton_workspace_size covers the structured
 * path only (the dense one needs O(nx^2) memory). */
#ifndef MFT_DENSE_WS_MAX_N
#define MFT_DENSE_WS_MAX_N 64
#endif

static size_t mft__dense_ws_bytes(int nx)
{
    size_t n = (size_t)nx;
    /* the pivots take a double slot each so the size stays a multiple of 8:
     * mft_quasistatic places its state vectors right after this workspace */
    return sizeof(double) * (3 * n * n + 11 * n) + 64;
}
/* Structured workspace for any model with at most nx unknowns. */
static size_t mft__band_ws_bytes(int nx)
{
    int N = (nx + 2 + 8) / 9, d, ne, kl, n2, nxu;
    size_t W, e;
    if (N < 1) N = 1;
    nxu = 9 * N - 1; /* the largest model of N modules (displacement control) */
    if (mft__blay_dims(nxu, &n2, &d, &ne, &kl) != MFT_OK) return 0;
    W = (size_t)(3 * kl + 1); e = (size_t)ne;
    return sizeof(double) * (3 * e * W + 5 * e + 10 * (size_t)nxu) + (mft__blay_bytes(nxu) + 15) / 8 * 8 + 64;
}
/* Which path mft_newton takes: 1 structured, 0 dense. */
static int mft__use_band(int solver, int N)
{
    return solver == MFT_SOLVER_STRUCTURED || (solver == MFT_SOLVER_LU && N >= MFT_STRUCTURED_MIN_N);
}

MFT__DEF size_t mft_newton_workspace_size(int nx)
{
    int nd = nx < 9 * MFT_DENSE_WS_MAX_N - 1 ? nx : 9 * MFT_DENSE_WS_MAX_N - 1;
    size_t d = mft__dense_ws_bytes(nd), b = mft__band_ws_bytes(nx);
    if (nx < 1) return mft__dense_ws_bytes(1);
    return d > b ? d : b;
}

MFT__DEF size_t mft_newton_workspace_size_solver(int nx, int solver)
{
    return mft__use_band(solver, (nx + 2) / 9) ? mft__band_ws_bytes(nx) : mft__dense_ws_bytes(nx);
}

typedef struct mft__nws {
    double   *J, *A, *N2, *r, *dx, *xt, *rt, *rs, *cs, *b, *d0, *x0, *xc;
    int      *piv;
    int       band;  /* 1: J, A, N2 are bands of the structured layout L     */
    mft__blay L;
    double   *re;    /* (ne) extended right-hand side / solution            */
    int       window; /* > 0: a relaxation run whose residual has stayed
                         within 0.5 .. 10 x its best for this many
                         iterations is looked at by the stall test of
                         mft__qs_snap (mft__stall_energy); 0: off            */
    int       fin_iter; /* > 0: the Newton budget of each Newton run of
                         mft__relax_finish (a snap: the ramp's own, not the
                         snap's 200 x); 0: the run's max_iter               */
    int       stuck;  /* 1: the last relaxation run ended stuck: it closed a
                         limit cycle, or its last MFT__RELAX_STUCK iterations
                         did not reach a tenth of the best residual before
                         them (runs of at least 2 MFT__RELAX_STUCK)           */
} mft__nws;

static void mft__nws_layout(mft__nws *w, void *mem, int nx)
{
    size_t n = (size_t)nx;
    double *p = (double *)mem;
    w->band = 0;
    w->J = p; p += n * n;
    w->A = p; p += n * n;
    w->N2 = p; p += n * n;
    w->r = p; p += n; w->dx = p; p += n; w->xt = p; p += n; w->rt = p; p += n;
    w->rs = p; p += n; w->cs = p; p += n; w->b = p; p += n; w->d0 = p; p += n;
    w->x0 = p; p += n; w->xc = p; p += n;
    w->piv = (int *)p;
    w->re = NULL;
    w->window = w->fin_iter = 0;
}

static int mft__nws_layout_band(mft__nws *w, void *mem, const mft_model *M, int control)
{
    int nx = mft_model_nx(M, control), N, d, ne, kl;
    size_t n = (size_t)nx, e, W;
    double *p = (double *)mem;
    if (mft__blay_dims(nx, &N, &d, &ne, &kl) != MFT_OK) return MFT_ERR_ARG;
    e = (size_t)ne; W = (size_t)(3 * kl + 1);
    w->band = 1;
    w->window = w->fin_iter = 0;
    w->J = p; p += e * W;
    w->A = p; p += e * W;
    w->N2 = p; p += e * W;
    w->r = p; p += n; w->dx = p; p += n; w->xt = p; p += n; w->rt = p; p += n;
    w->b = p; p += n; w->d0 = p; p += n; w->x0 = p; p += n; w->xc = p; p += n; p += 2 * n;
    w->rs = p; p += e; w->cs = p; p += e; w->re = p; p += e; p += e;
    w->piv = (int *)p; p += e; /* e doubles hold e ints */
    return mft__blay_init(&w->L, M, control, p);
}

/* Residual and Jacobian (into Jb: dense matrix or band) on the path of w. */
static int mft__nws_residual(const mft_model *M, const mft_load *load, const double *x, double *r, double *Jb,
                             mft__nws *w)
{
    mft__jsink s;
    if (!w->band) return mft_residual(M, load, x, r, Jb);
    s.H = NULL; s.ld = 0; s.L = &w->L; s.B = Jb;
    return mft__residual_gen(M, load, x, r, &s);
}
static double *mft__nws_diag(mft__nws *w, double *Jb, int nx, int i)
{
    if (w->band) return Jb + (size_t)w->L.perm[i] * (size_t)w->L.W + (size_t)w->L.kl;
    return Jb + (size_t)i * (size_t)nx + (size_t)i;
}
static size_t mft__nws_jsize(const mft__nws *w, int nx)
{
    return w->band ? (size_t)w->L.ne * (size_t)w->L.W : (size_t)nx * (size_t)nx;
}

/* Structured factorization (docs/MODEL.md "structured solve"): A (band of
 * the extended system) is equilibrated (row scales rs, column scales cs, the
 * same rule as the dense path) and factored in place, in one pass over the
 * band: at step s row s gets its row scale and enters the column maxima,
 * column s - kl is then complete, row s - kl - ku (whose columns all are) is
 * scaled, and column s - 2 kl - ku (whose rows all are) is eliminated. The
 * numbers are those of the three equilibration passes and then the LU; a
 * pivot at or below 1e-14 times the largest scaled entry is reported once
 * the pass is done (A and piv then hold no factorization). */
static int mft__band_factor(mft__blay *L, double *A, double *rs, double *cs, int *piv)
{
    int ne = L->ne, kl = L->kl, ku = L->ku, W = L->W, j, s, nan = 0;
    double amax = 0.0, bmin = HUGE_VAL;
    for (j = 0; j < ne; ++j) cs[j] = 0.0;
    for (s = 0; s < ne + 2 * kl + ku; ++s) {
        int c = s - kl, i2 = s - kl - ku, k = i2 - kl;
        if (s < ne) {
            const double *ri = A + (size_t)s * W + kl - s;
            int j0 = s - kl > 0 ? s - kl : 0, j1 = s + ku < ne - 1 ? s + ku : ne - 1;
            double m = 0.0, r;
            for (j = j0; j <= j1; ++j) if (fabs(ri[j]) > m) m = fabs(ri[j]);
            rs[s] = r = m > 0.0 ? 1.0 / m : 1.0;
            for (j = j0; j <= j1; ++j) { double v = fabs(ri[j]) * r; if (v > cs[j]) cs[j] = v; }
        }
        if (c >= 0 && c < ne) cs[c] = cs[c] > 0.0 ? 1.0 / cs[c] : 1.0;
        if (i2 >= 0 && i2 < ne) {
            double *ri = A + (size_t)i2 * W + kl - i2;
            int j0 = i2 - kl > 0 ? i2 - kl : 0, j1 = i2 + ku < ne - 1 ? i2 + ku : ne - 1;
            for (j = j0; j <= j1; ++j) { ri[j] *= rs[i2] * cs[j]; if (fabs(ri[j]) > amax) amax = fabs(ri[j]); }
        }
        if (k >= 0 && k < ne) {
            double b = mft__band_lu_col(ne, kl, ku, W, A, piv, k);
            if (b != b) nan = 1;
            else if (b < bmin) bmin = b;
        }
    }
    return nan || !(bmin > 1e-14 * amax) ? MFT_ERR_SINGULAR : MFT_OK;
}
/* x = s * A^-1 b on the unknowns (nx entries; the auxiliary rows get 0),
 * A factored by mft__band_factor; re: ne scratch. */
static void mft__band_fsolve(const mft__blay *L, const double *A, const double *rs, const double *cs, const int *piv,
                             const double *b, double s, double *x, double *re)
{
    int i;
    for (i = 0; i < L->ne; ++i) re[i] = 0.0;
    for (i = 0; i < L->nx; ++i) re[L->perm[i]] = s * b[i] * rs[L->perm[i]];
    mft__band_solve(L->ne, L->kl, L->ku, L->W, A, piv, re);
    for (i = 0; i < L->nx; ++i) x[i] = re[L->perm[i]] * cs[L->perm[i]];
}
/* A dx = -r on the structured path (A destroyed). */
static int mft__band_linsolve(mft__blay *L, double *A, const double *r, double *dx, double *rs, double *cs,
                              double *re, int *piv)
{
    int st = mft__band_factor(L, A, rs, cs, piv);
    if (st != MFT_OK) return st;
    mft__band_fsolve(L, A, rs, cs, piv, r, -1.0, dx, re);
    return MFT_OK;
}

static double mft__maxabs(const double *v, int n)
{
    double m = 0.0;
    int i;
    for (i = 0; i < n; ++i) if (fabs(v[i]) > m) m = fabs(v[i]);
    return m;
}
static double mft__norm2sq(const double *v, int n)
{
    double s = 0.0;
    int i;
    for (i = 0; i < n; ++i) s += v[i] * v[i];
    return s;
}

/* Solve A dx = -r with row/column equilibration through the chosen back end.
 * A is destroyed. */
/* Row/column equilibration of the dense A in place: rs = 1 / row max,
 * cs = 1 / column max of the row-scaled matrix. */
static void mft__dense_scale(int n, double *A, double *rs, double *cs)
{
    int i, j;
    for (i = 0; i < n; ++i) { rs[i] = 0.0; cs[i] = 0.0; }
    for (i = 0; i < n; ++i)
        for (j = 0; j < n; ++j) if (fabs(A[i * n + j]) > rs[i]) rs[i] = fabs(A[i * n + j]);
    for (i = 0; i < n; ++i) rs[i] = rs[i] > 0.0 ? 1.0 / rs[i] : 1.0;
    for (i = 0; i < n; ++i)
        for (j = 0; j < n; ++j) {
            double v = fabs(A[i * n + j]) * rs[i];
            if (v > cs[j]) cs[j] = v;
        }
    for (j = 0; j < n; ++j) cs[j] = cs[j] > 0.0 ? 1.0 / cs[j] : 1.0;
    for (i = 0; i < n; ++i)
        for (j = 0; j < n; ++j) A[i * n + j] *= rs[i] * cs[j];
}

/* The dense LU solve of the Newton loop: copy, diagonal shift (relaxation:
 * shift[i] on the first ns diagonal entries), equilibration and the largest
 * entry fused into one pass over J that finds the non-zero entries of each
 * row and passes over those only: for n <= 64 as a bit pattern per row
 * (mft__nz_mask, the pattern mft__lu_factor_bits then starts from), else
 * as lists (CSR in the free scratch sc of 2 n*n ints, n >= 3); the factors'
 * lists then take sc. The same numbers as copy + mft__dense_scale +
 * mft_lu_solve (the maxima do not depend on the order of the entries). */
static double mft__dense_shifted(const double *ji, int i, int j, const double *shift, int ns)
{
    return j == i && i < ns ? ji[i] + shift[i] : ji[j];
}
static int mft__dense_lu_step_bits(int n, const double *J, double *A, const double *shift, int ns, const double *r,
                                   double *dx, double *rs, double *cs, int *piv, int *sc)
{
    unsigned long long row[64], m;
    int i, j;
    double amax = 0.0;
    row[0] = 0ULL; /* n >= 1 */
    for (j = 0; j < n; ++j) cs[j] = 0.0;
    for (i = 0; i < n; ++i) {
        const double *ji = J + (size_t)i * n;
        double mx = 0.0, ri;
        /* the diagonal entry is listed (shifted) even when J has a zero there */
        row[i] = mft__nz_mask(ji, n) | MFT__BIT(i);
        for (m = row[i]; m; m &= m - 1) {
            double v = fabs(mft__dense_shifted(ji, i, mft__ctz64(m), shift, ns));
            if (v > mx) mx = v;
        }
        rs[i] = ri = mx > 0.0 ? 1.0 / mx : 1.0;
        for (m = row[i]; m; m &= m - 1) {
            double u;
            j = mft__ctz64(m);
            u = fabs(mft__dense_shifted(ji, i, j, shift, ns)) * ri;
            if (u > cs[j]) cs[j] = u;
        }
    }
    for (j = 0; j < n; ++j) cs[j] = cs[j] > 0.0 ? 1.0 / cs[j] : 1.0;
    memset(A, 0, sizeof(double) * (size_t)n * (size_t)n);
    for (i = 0; i < n; ++i) {
        const double *ji = J + (size_t)i * n;
        double *ai = A + (size_t)i * n, ri = rs[i];
        unsigned long long nz = 0ULL;
        for (m = row[i]; m; m &= m - 1) {
            j = mft__ctz64(m);
            ai[j] = mft__dense_shifted(ji, i, j, shift, ns) * (ri * cs[j]);
            if (ai[j] != 0.0 || ai[j] != ai[j]) nz |= MFT__BIT(j);
            if (fabs(ai[j]) > amax) amax = fabs(ai[j]);
        }
        row[i] = nz; /* the pattern of A's row, as mft__nz_mask would find it */
        dx[i] = -r[i] * ri;
    }
    if (mft__lu_factor_bits(n, A, piv, amax, sc, row) != MFT_OK) return MFT_ERR_SINGULAR;
    mft__lu_apply(n, A, piv, dx, sc);
    for (j = 0; j < n; ++j) dx[j] *= cs[j];
    return MFT_OK;
}
static int mft__dense_lu_step(int n, const double *J, double *A, const double *shift, int ns, const double *r,
                              double *dx, double *rs, double *cs, int *piv, int *sc)
{
    int i, j, t, *rp = sc, *ci = sc + n + 1;
    double amax = 0.0;
    if (n <= 64) return mft__dense_lu_step_bits(n, J, A, shift, ns, r, dx, rs, cs, piv, sc);
    rp[0] = 0;
    for (j = 0; j < n; ++j) cs[j] = 0.0;
    for (i = 0; i < n; ++i) {
        const double *ji = J + (size_t)i * n;
        double m = 0.0, ri;
        int q = rp[i];
        for (j = 0; j < n; ++j) if (ji[j] != 0.0 || j == i) { ci[q++] = j; if (fabs(mft__dense_shifted(ji, i, j, shift, ns)) > m) m = fabs(mft__dense_shifted(ji, i, j, shift, ns)); }
        rp[i + 1] = q;
        rs[i] = ri = m > 0.0 ? 1.0 / m : 1.0;
        for (t = rp[i]; t < q; ++t) {
            double u = fabs(mft__dense_shifted(ji, i, ci[t], shift, ns)) * ri;
            if (u > cs[ci[t]]) cs[ci[t]] = u;
        }
    }
    for (j = 0; j < n; ++j) cs[j] = cs[j] > 0.0 ? 1.0 / cs[j] : 1.0;
    memset(A, 0, sizeof(double) * (size_t)n * (size_t)n);
    for (i = 0; i < n; ++i) {
        const double *ji = J + (size_t)i * n;
        double *ai = A + (size_t)i * n, ri = rs[i];
        for (t = rp[i]; t < rp[i + 1]; ++t) {
            j = ci[t];
            ai[j] = mft__dense_shifted(ji, i, j, shift, ns) * (ri * cs[j]);
            if (fabs(ai[j]) > amax) amax = fabs(ai[j]);
        }
        dx[i] = -r[i] * ri;
    }
    if (mft__lu_factor_amax(n, A, piv, amax, sc) != MFT_OK) return MFT_ERR_SINGULAR;
    mft__lu_apply(n, A, piv, dx, sc);
    for (j = 0; j < n; ++j) dx[j] *= cs[j];
    return MFT_OK;
}

static int mft__linsolve(int solver, int n, double *A, const double *r, double *dx, mft__nws *w, double lm)
{
    int i, j, k, st;
    mft__dense_scale(n, A, w->rs, w->cs);
    for (i = 0; i < n; ++i) w->b[i] = -r[i] * w->rs[i];
    if (solver == MFT_SOLVER_GN_CHOLESKY || solver == MFT_SOLVER_LAPACK_CHOL) {
        /* normal equations (A^T A + lm I) y = A^T b */
        double *N2 = w->N2;
        for (i = 0; i < n; ++i) {
            for (j = i; j < n; ++j) {
                double s = 0.0;
                for (k = 0; k < n; ++k) s += A[k * n + i] * A[k * n + j];
                N2[i * n + j] = N2[j * n + i] = s;
            }
            N2[i * n + i] += lm;
        }
        for (i = 0; i < n; ++i) {
            double s = 0.0;
            for (k = 0; k < n; ++k) s += A[k * n + i] * w->b[k];
            dx[i] = s;
        }
        if (solver == MFT_SOLVER_GN_CHOLESKY) st = mft_cholesky_solve(n, N2, dx);
        else {
#ifdef MFT_USE_LAPACKE
            st = LAPACKE_dposv(LAPACK_ROW_MAJOR, 'U', n, 1, N2, n, dx, 1) == 0 ? MFT_OK : MFT_ERR_SINGULAR;
#else
            st = MFT_ERR_UNSUPPORTED;
#endif
        }
    } else {
        for (i = 0; i < n; ++i) dx[i] = w->b[i];
        if (solver == MFT_SOLVER_LU || solver == MFT_SOLVER_DENSE_LU) st = mft_lu_solve(n, A, dx, w->piv);
        else {
#ifdef MFT_USE_LAPACKE
            st = LAPACKE_dgesv(LAPACK_ROW_MAJOR, n, 1, A, n, w->piv, dx, 1) == 0 ? MFT_OK : MFT_ERR_SINGULAR;
#else
            st = MFT_ERR_UNSUPPORTED;
#endif
        }
    }
    if (st != MFT_OK) return st;
    for (j = 0; j < n; ++j) dx[j] *= w->cs[j];
    return MFT_OK;
}

/* The state of a pseudo-transient run between two iterations. A run that
 * used its budget without converging saves it (it > 0) and a later run
 * with a larger budget resumes from it: the same iterates as one longer run
 * (mft_relax_stable's retry continues its first relaxation instead of
 * repeating it). cyc: the period of a limit cycle the run skipped. */
typedef struct mft__ptc {
    int    it, since_best, c_since, c_power, c_lam, c_on, c_valid, c_period, cyc;
    double tau, tau_cap, best, step, c_tau, c_best, c_cap;
    double x[MFT_STATE_MAX_X + 1], d0[MFT_STATE_MAX_X + 1], xc[MFT_STATE_MAX_X + 1];
} mft__ptc;

/* The window of the stall test of a snap's relaxation (mft__qs_snap,
 * mft__stall_energy, docs/MODEL.md §16): a run whose residual has stayed
 * flat, neither below half its best nor above 10 x it (a passage past the
 * ghost of a vanished equilibrium lifts it above), for MFT__QS_SNAP_WINDOW
 * times the ramp's Newton budget (a tenth of the snap's), at least
 * MFT__QS_SNAP_WINDOW_MIN iterations, is looked at then and every half
 * window after */
#define MFT__QS_SNAP_WINDOW 20
#define MFT__QS_SNAP_WINDOW_MIN 1000
static int mft__qs_window(int max_iter)
{
    return max_iter > MFT_NEWTON_MAX_ITER / MFT__QS_SNAP_WINDOW ? MFT_NEWTON_MAX_ITER
           : (MFT__QS_SNAP_WINDOW * max_iter > MFT__QS_SNAP_WINDOW_MIN ? MFT__QS_SNAP_WINDOW * max_iter : MFT__QS_SNAP_WINDOW_MIN);
}

/* The status message of a relaxation caught in a limit cycle. */
static void mft__cycle_msg(char *msg, int period, int it, double res)
{
    (void)mft__fail(msg, MFT_ERR_NOT_CONVERGED,
                    "relaxation: limit cycle (period %d, seen by iteration %d, residual %.3g): more iterations cannot help",
                    period, it, res);
}

/* The window stall test of a snap's relaxation (w->window > 0,
 * docs/MODEL.md §16). While the residual stays flat (within 0.5 .. 10 x its
 * best) it is looked at every half window: the run goes on only if, over
 * the last half window, (a) the total potential energy went down by more
 * than 1e-12 of the sum of its terms' magnitudes (far above the rounding of
 * that sum: the flow is still travelling, as past the ghost of a vanished
 * equilibrium, where the residual stays up while the state moves), and (b)
 * the residual can still reach tol_res within the budget: at the rate its
 * smallest value fell from the half window before (geometric, the rate of a
 * flow creeping into a minimum), or at once when it did not fall (the
 * travel is not a creep, its end is not predictable). Else it stops:
 * more iterations cannot help. */
static double mft__stall_energy(const mft_model *M, const mft_load *load, const double *x, double *tol)
{
    mft_energies e;
    if (mft_energies_eval(M, load, x, &e) != MFT_OK) { *tol = HUGE_VAL; return 0.0; }
    *tol = 1e-12 * (fabs(e.helical) + fabs(e.connector) + fabs(e.external));
    return e.total;
}
/* iterations the residual needs from r1 to tol at the rate r0 -> r1 over n
 * iterations (0: the rate is not a creep, see above; INT_MAX: never) */
static int mft__stall_need(double r0, double r1, int n, double tol)
{
    double k;
    if (!(r1 < r0) || !(r0 < HUGE_VAL)) return 0;
    if (r1 <= tol) return 0;
    k = n * log(tol / r1) / log(r1 / r0);
    return k < 1e9 ? (int)ceil(k) : 1000000000;
}
/* (short: a driver's history puts its step in front, in MFT_MSG_LEN) */
static void mft__stall_msg(char *msg, int it, double rn, int window, double drop, double tol, int need, int left)
{
    if (!(drop > tol))
        (void)mft__fail(msg, MFT_ERR_NOT_CONVERGED, "relaxation stalled at iteration %d: energy not falling (residual %.2g flat for %d)",
                        it, rn, window);
    else
        (void)mft__fail(msg, MFT_ERR_NOT_CONVERGED, "relaxation stalled at iteration %d: creeping, %d more needed, %d left",
                        it, need, left);
}

/* One run of Newton (relax = 0, with backtracking on |r|^2) or pseudo-transient
 * continuation (relax = 1: A = J + D/tau on the q block, tau grown by the
 * switched-evolution-relaxation rule, so the iterates follow a damped
 * gradient flow into a stable equilibrium and end with full Newton steps).
 * ps (relax = 1, may be NULL): resumed from when ps->it > 0 (x is then
 * ps->x), saved into when the run ends unconverged at its budget. */
#define MFT__RELAX_STUCK 100
static int mft__relax_polish(const mft_model *M, const mft_load *load, double *x, int nx, const mft_newton_opts *o,
                             mft__nws *w, mft_solve_info *info, mft__ptc *ps);
/* mft__relax_polish: tried once, at this iteration of a run, when the
 * pseudo-time is at most MFT__POLISH_TAU; its Newton budget; the largest
 * distance (|dq|inf) from the iterate to the root it accepts */
#define MFT__POLISH_AT 30
#define MFT__POLISH_TAU 1.0
#define MFT__POLISH_ITER 30
#define MFT__POLISH_DIST 0.05
static int mft__newton_run(const mft_model *M, const mft_load *load, double *x, int nx,
                           const mft_newton_opts *o, int relax, mft__nws *w, mft_solve_info *info, mft__ptc *ps)
{
    int it, it0 = 0, i, st, nq = M->nq, cyc = 0;
    double res, res0 = 0.0, tau = 1.0, step = HUGE_VAL, best = HUGE_VAL, tau_cap = 1e12;
    int since_best = 0;
    double b_old = HUGE_VAL, b_new = HUGE_VAL; /* best residual before / in the last MFT__RELAX_STUCK iterations */
    /* stall test of the relaxation (docs/MODEL.md §8, "stall test"): a run
     * that has entered a limit cycle (Brent's cycle finding on the state:
     * x back within 1e-13 (1 + |x|) of a saved point with the same tau,
     * best residual, kick counter and cap, the residual far from converged,
     * twice with the same period) would repeat it until max_iter: it gives
     * up there (MFT_ERR_NOT_CONVERGED, mft__cycle_msg) */
    double c_tau = 0.0, c_best = 0.0, c_cap = 0.0;
    int c_since = 0, c_power = 1, c_lam = 0, c_on = relax && w->xc != NULL, c_valid = 0, c_period = 0;
    /* Newton polish (mft__relax_polish): mft_relax_stable's first runs (ps)
     * in two-ended-gap models */
    int polish = relax && ps && !(ps->it > 0) && mft__has_two_ended_gap(M);
    /* the window stall test (w->window > 0, mft__stall_energy): the best
     * residual by halves, the iteration from which the residual has stayed
     * within 0.5 .. 10 x it, the energy at the last half-window mark and
     * the smallest residual in the half window before it (wmin_a) and
     * since (wmin) */
    double wbest = HUGE_VAL, wen = 0.0, wtol = 0.0, wmin = HUGE_VAL, wmin_a = HUGE_VAL;
    int wbest_it = 0;
    w->stuck = 0;
    if (!relax) ps = NULL;
    if (ps && ps->it > 0) memcpy(x, ps->x, sizeof(double) * (size_t)nx);
    st = mft__nws_residual(M, load, x, w->r, w->J, w);
    if (st != MFT_OK) return st;
    res = mft__maxabs(w->r, nx);
    if (ps && ps->it > 0) {
        it0 = ps->it; since_best = ps->since_best; c_since = ps->c_since; c_power = ps->c_power; c_lam = ps->c_lam;
        c_on = ps->c_on; c_valid = ps->c_valid; c_period = ps->c_period; cyc = ps->cyc;
        tau = ps->tau; tau_cap = ps->tau_cap; best = ps->best; step = ps->step;
        c_tau = ps->c_tau; c_best = ps->c_best; c_cap = ps->c_cap;
        memcpy(w->d0, ps->d0, sizeof(double) * (size_t)nq);
        if (c_on) memcpy(w->xc, ps->xc, sizeof(double) * (size_t)nx);
        if (cyc > 0 && o->max_iter > it0) {
            /* the limit cycle goes on: skip its whole periods, run the rest
             * (the final iterate of the full run, as above) */
            int skip = (o->max_iter - it0) / cyc * cyc;
            mft__cycle_msg(info->msg, cyc, it0, res);
            it0 += skip;
            info->iterations += skip;
            MFT_RELAX_TRACE("skip", MFT_ERR_NOT_CONVERGED, skip);
        }
        ps->it = 0;
    } else for (i = 0; i < nq; ++i) w->d0[i] = fabs(*mft__nws_diag(w, w->J, nx, i)) + 1e-12;
    res0 = res;
    wbest = res; wbest_it = it0;
    for (it = it0; it < o->max_iter; ++it) {
        double f0 = mft__norm2sq(w->r, nx), alpha = 1.0, xn;
        info->iterations++;
        if (res < o->tol_res && step < o->tol_step) { info->res_norm = res; info->step_norm = step; return MFT_OK; }
        if (polish && it == MFT__POLISH_AT && tau <= MFT__POLISH_TAU) {
            int sp = mft__relax_polish(M, load, x, nx, o, w, info, ps);
            if (sp != 0) return sp > 0 ? MFT_OK : sp;
        }
        if (!w->band && (o->solver == MFT_SOLVER_LU || o->solver == MFT_SOLVER_DENSE_LU)) {
            if (relax) for (i = 0; i < nq; ++i) w->b[i] = w->d0[i] / tau;
            st = mft__dense_lu_step(nx, w->J, w->A, w->b, relax ? nq : 0, w->r, w->dx, w->rs, w->cs, w->piv, (int *)w->N2);
        } else if (w->band) {
            /* factored in place: J is not read again before the next
             * assembly (the accepted point's Jacobian is assembled into N2,
             * or J is reassembled), which saves a copy of the band per
             * iteration; a failed factorization reassembles it below */
            if (relax) for (i = 0; i < nq; ++i) *mft__nws_diag(w, w->J, nx, i) += w->d0[i] / tau;
            st = mft__band_linsolve(&w->L, w->J, w->r, w->dx, w->rs, w->cs, w->re, w->piv);
            if (st != MFT_OK && relax) {
                int s2 = mft__nws_residual(M, load, x, w->r, w->J, w);
                if (s2 != MFT_OK) return s2;
            }
        } else {
            memcpy(w->A, w->J, sizeof(double) * mft__nws_jsize(w, nx));
            if (relax) for (i = 0; i < nq; ++i) *mft__nws_diag(w, w->A, nx, i) += w->d0[i] / tau;
            st = mft__linsolve(o->solver, nx, w->A, w->r, w->dx, w, o->lm);
        }
        if (st != MFT_OK) {
            if (!relax) return st;
            tau *= 0.1; /* more damping */
            if (tau < 1e-12) return st;
            c_valid = 0;
            continue;
        }
        /* step-size test on the coordinates q only: a multiplier of a degenerate
         * contact (w0 of a wedge, LICQ fails at q = 0) is not identifiable as
         * eps -> 0 and creeps without changing the state (docs/MODEL.md) */
        xn = mft__maxabs(x, nq);
        step = mft__maxabs(w->dx, nq) / (1.0 + xn);
        /* backtracking line search on |r|^2 (Newton) or a plain step (relaxation) */
        for (;;) {
            for (i = 0; i < nx; ++i) w->xt[i] = x[i] + alpha * w->dx[i];
            /* the full step is nearly always accepted: assemble its Jacobian now
             * (into N2, free after the solve) instead of evaluating the
             * residual twice at the accepted point */
            st = mft__nws_residual(M, load, w->xt, w->rt, alpha == 1.0 ? w->N2 : NULL, w);
            if (st == MFT_OK) {
                double f1 = mft__norm2sq(w->rt, nx);
                if (relax || f1 <= (1.0 - 1e-4 * alpha) * f0 || alpha < 1e-3) break;
            }
            alpha *= 0.5;
            if (alpha < 1e-6) break;
        }
        if (st != MFT_OK) {
            if (!relax) return st;
            tau *= 0.1; c_valid = 0;
            if (w->band && (st = mft__nws_residual(M, load, x, w->r, w->J, w)) != MFT_OK) return st;
            continue;
        }
        memcpy(x, w->xt, sizeof(double) * (size_t)nx);
        step *= alpha;
        if (alpha == 1.0) {
            double *t = w->J;
            w->J = w->N2; w->N2 = t;
            memcpy(w->r, w->rt, sizeof(double) * (size_t)nx);
        } else {
            st = mft__nws_residual(M, load, x, w->r, w->J, w);
            if (st != MFT_OK) return st;
        }
        {
            double rn = mft__maxabs(w->r, nx);
            /* pseudo-time grows geometrically while the residual stays bounded: the
             * residual does not fall during a snap (the force imbalance persists
             * while the folds cross the spinodal), so the SER rule would stall */
            if (relax) {
                tau *= rn < res ? 2.0 : 0.5;
                /* a kink of a piecewise-linear law (slope k2 < 0 next to k3 > 0)
                 * can hold Newton-like steps (large tau) in a limit cycle in
                 * which the x2 / x0.5 rule alternates for ever: when the
                 * residual has not beaten its best for 15 iterations, fall back
                 * to the damped flow (tau at its floor, capped for 30 more
                 * iterations) which crosses the kink */
                if (it < o->max_iter - MFT__RELAX_STUCK) b_old = fmin(b_old, rn); else b_new = fmin(b_new, rn);
                if (rn < 0.9 * best) { best = rn; since_best = 0; }
                else if (++since_best >= 15) { tau = 0.5; tau_cap = 4.0; since_best = -15; }
                if (since_best == 0 && tau_cap < 1e12) tau_cap *= 4.0;
                if (tau > tau_cap) tau = tau_cap;
                if (tau > 1e12) tau = 1e12;
                if (tau < 0.5) tau = 0.5;
                if (w->window > 0) {
                    /* wbest_it: where the residual last halved its best or
                     * rose above 10 x it (the escape from a ghost), or
                     * where the window test last let the run go on */
                    int flat = it + 1 - wbest_it, half = w->window / 2;
                    if (rn < 0.5 * wbest) { wbest = rn; wbest_it = it + 1; }
                    else if (rn > 10.0 * wbest) wbest_it = it + 1;
                    if (wbest_it == it + 1) wmin = HUGE_VAL; /* the flat stretch starts again */
                    else if ((wmin = fmin(wmin, rn)), flat == half) {
                        wen = mft__stall_energy(M, load, x, &wtol); wmin_a = wmin; wmin = HUGE_VAL;
                    } else if (flat >= w->window) {
                        double e = mft__stall_energy(M, load, x, &wtol);
                        int need = mft__stall_need(wmin_a, wmin, half, o->tol_res);
                        if (wen - e > wtol && it + 1 + need <= o->max_iter) {
                            wbest_it = it + 1 - half; wen = e; wmin_a = wmin; wmin = HUGE_VAL; /* it can still arrive */
                        } else {
                            res = rn; ++it;
                            w->stuck = 1;
                            mft__stall_msg(info->msg, it, rn, w->window, wen - e, wtol, need, o->max_iter - it);
                            MFT_RELAX_TRACE("cut", MFT_ERR_NOT_CONVERGED, it);
                            break;
                        }
                    }
                }
            }
            else if (alpha < 1e-3 && rn > 0.999 * res) { res = rn; break; } /* stalled */
            res = rn;
        }
        if (c_on) {
            int closed = 0;
            if (c_valid && tau == c_tau && best == c_best && since_best == c_since && tau_cap == c_cap &&
                res > 1e3 * o->tol_res) {
                double d = 0.0, xm = 0.0;
                for (i = 0; i < nx; ++i) {
                    double e = fabs(x[i] - w->xc[i]);
                    if (e > d) d = e;
                    if (fabs(x[i]) > xm) xm = fabs(x[i]);
                }
                closed = d <= 1e-13 * (1.0 + xm);
            }
            if (closed) {
                /* closed with period c_lam + 1; stop once a second period
                 * from a fresh save closes with the same length */
                if (c_period == c_lam + 1) {
                    /* a limit cycle: more iterations cannot help. A
                     * resumable run (ps) stops here: its resumption or
                     * its caller's retry goes on from this state. Else skip
                     * the remaining whole periods and run the rest, so that
                     * the final iterate (callers may use it) is the one of
                     * the full run up to the cycle's rounding */
                    int left = o->max_iter - 1 - it, skip = left / c_period * c_period;
                    c_on = 0;
                    cyc = c_period;
                    w->stuck = 1;
                    mft__cycle_msg(info->msg, cyc, it + 1, res);
                    if (ps) { ++it; MFT_RELAX_TRACE("cut", MFT_ERR_NOT_CONVERGED, it); break; }
                    it += skip;
                    info->iterations += skip;
                    MFT_RELAX_TRACE("skip", MFT_ERR_NOT_CONVERGED, skip);
                    continue;
                }
                c_period = c_lam + 1;
                c_valid = 0;
            } else if (c_period > 0 && c_lam + 1 >= c_period) c_period = 0;
            if (!c_valid || ++c_lam >= c_power) {
                memcpy(w->xc, x, sizeof(double) * (size_t)nx);
                c_tau = tau; c_best = best; c_since = since_best; c_cap = tau_cap;
                if (c_valid) c_power *= 2;
                c_lam = 0; c_valid = 1;
            }
        }
    }
    (void)res0;
    info->res_norm = res;
    info->step_norm = step;
    if (res < o->tol_res && step < o->tol_step) return MFT_OK;
    if (relax && o->max_iter >= 2 * MFT__RELAX_STUCK && b_new > 0.1 * b_old) w->stuck = 1;
    if (ps) {
        ps->it = it; ps->since_best = since_best; ps->c_since = c_since; ps->c_power = c_power; ps->c_lam = c_lam;
        ps->c_on = c_on; ps->c_valid = c_valid; ps->c_period = c_period; ps->cyc = cyc;
        ps->tau = tau; ps->tau_cap = tau_cap; ps->best = best; ps->step = step;
        ps->c_tau = c_tau; ps->c_best = c_best; ps->c_cap = c_cap;
        memcpy(ps->x, x, sizeof(double) * (size_t)nx);
        memcpy(ps->d0, w->d0, sizeof(double) * (size_t)nq);
        if (c_on) memcpy(ps->xc, w->xc, sizeof(double) * (size_t)nx);
    }
    return MFT_ERR_NOT_CONVERGED;
}

/* Finish of a relaxation that ended stuck: it closed a limit cycle (the
 * stall test of mft__newton_run), or in a run of at least 2 MFT__RELAX_STUCK
 * iterations its last MFT__RELAX_STUCK did not bring the residual below a
 * tenth of its best before them; a run that is still making progress, or
 * too short to tell, is left alone, so max_iter keeps bounding it
 * (docs/MODEL.md §8, "Newton finish"). Where the damped flow ends in a limit cycle around a contact
 * kink (the two ends of a connector gap taking turns as its minimum, a
 * period-2 cycle the pseudo-time step cannot damp: the soft-min switches
 * over tau = eps while the iterates move 1e-3), plain Newton with its line
 * search converges from the relaxed point. Where a closed module is held
 * both by its own fold contact and by a connector's two ends, the split of
 * the force between the two multipliers is fixed only through the
 * smoothing, and Newton can stall a few 1e-5 from the root with that split
 * wrong; the relaxation, run again from there, settles it (its q damping
 * leaves the multipliers free). Newton's line search can also stall at one
 * phase of a cycle and not at the next: last, Newton is tried from each of
 * the next 16 points of the damped flow from the relaxed point. The result replaces the relaxed point only
 * if it is the same state: the same fold states (the basin the flow chose)
 * and stable (the constrained reduced Hessian, §9), so a relaxation still
 * returns only stable states; else x is the relaxed point again and the
 * result stays MFT_ERR_NOT_CONVERGED. Admissibility (§8b) stays the
 * callers' test, as for any converged relaxation (the sweep's max_angle,
 * the drivers' per-step check). */
static int mft__relax_finish(const mft_model *M, const mft_load *load, double *x, int nx,
                             const mft_newton_opts *o, mft__nws *w, mft_solve_info *info)
{
    int b0[2 * MFT_MAX_MODULES], b1[2 * MFT_MAX_MODULES], nb, i, st, same;
    mft_stability_info si;
    mft_newton_opts o1 = *o, on = *o;
    int k;
    char msg[MFT_MSG_LEN]; /* why the relaxation failed: kept if the finish fails too */
    memcpy(msg, info->msg, sizeof msg);
    if (w->fin_iter > 0 && w->fin_iter < on.max_iter) on.max_iter = w->fin_iter;
    memcpy(w->x0, x, sizeof(double) * (size_t)nx);
    nb = mft_fold_states(M, x, b0);
    st = mft__newton_run(M, load, x, nx, &on, 0, w, info, NULL);
    if (st == MFT_ERR_NOT_CONVERGED) st = mft__newton_run(M, load, x, nx, o, 1, w, info, NULL);
    /* Newton's line search can stall at one phase of a cycle and not at
     * another: step along the damped flow from the relaxed point, one
     * iteration at a time, and try Newton from each of the next 16 points */
    o1.max_iter = 1;
    if (st == MFT_ERR_NOT_CONVERGED) memcpy(x, w->x0, sizeof(double) * (size_t)nx);
    for (k = 0; k < 16 && st == MFT_ERR_NOT_CONVERGED; ++k) {
        (void)mft__newton_run(M, load, x, nx, &o1, 1, w, info, NULL);
        memcpy(w->xc, x, sizeof(double) * (size_t)nx); /* the walk point (xc is scratch between runs) */
        st = mft__newton_run(M, load, x, nx, &on, 0, w, info, NULL);
        if (st == MFT_ERR_NOT_CONVERGED) memcpy(x, w->xc, sizeof(double) * (size_t)nx);
    }
    same = st == MFT_OK && mft_fold_states(M, x, b1) == nb;
    for (i = 0; same && i < nb; ++i) same = b0[i] == b1[i];
    if (same) {
        st = mft_stability(M, load, x, &si, NULL, NULL);
        same = st == MFT_OK && si.stable;
    }
    if (same) return MFT_OK;
    memcpy(x, w->x0, sizeof(double) * (size_t)nx);
    memcpy(info->msg, msg, sizeof msg);
    return st == MFT_ERR_NOMEM ? st : MFT_ERR_NOT_CONVERGED;
}

/* Newton finish of a relaxation still running (mft_relax_stable's runs,
 * ps != NULL, in a model with a two-ended connector gap): plain Newton with
 * its line search from the current iterate x, at most MFT__POLISH_ITER
 * iterations. Taken only where the flow is already in the basin of a
 * stable minimum: Newton converges, to the same fold states as x, and the
 * constrained reduced Hessian there is positive definite (stable, §9);
 * there Newton converges quadratically to the minimum the damped flow
 * approaches (docs/MODEL.md §8, "Newton polish"). Returns 1 (x is the
 * root, info has its norms), 0 (not taken: x, the Jacobian and residual
 * of w at x, w->d0 and w->stuck are as before, so the relaxation goes on
 * with the same iterates) or a negative code (out of memory). ps->x and
 * ps->d0 hold the saved iterate (they are free while a run is going). */
static int mft__relax_polish(const mft_model *M, const mft_load *load, double *x, int nx, const mft_newton_opts *o,
                             mft__nws *w, mft_solve_info *info, mft__ptc *ps)
{
    int b0[2 * MFT_MAX_MODULES], b1[2 * MFT_MAX_MODULES], nb, i, st, same, stuck = w->stuck;
    double d = 0.0;
    mft_newton_opts on = *o;
    mft_solve_info in;
    mft_stability_info si;
    memset(&in, 0, sizeof in);
    memcpy(ps->x, x, sizeof(double) * (size_t)nx);
    memcpy(ps->d0, w->d0, sizeof(double) * (size_t)M->nq);
    nb = mft_fold_states(M, x, b0);
    on.max_iter = MFT__POLISH_ITER;
    st = mft__newton_run(M, load, x, nx, &on, 0, w, &in, NULL);
    info->iterations += in.iterations;
    for (i = 0; i < M->nq; ++i) if (fabs(x[i] - ps->x[i]) > d) d = fabs(x[i] - ps->x[i]);
    same = st == MFT_OK && d <= MFT__POLISH_DIST && mft_fold_states(M, x, b1) == nb;
    for (i = 0; same && i < nb; ++i) same = b0[i] == b1[i];
    if (same) {
        st = mft_stability(M, load, x, &si, NULL, NULL);
        if (st == MFT_ERR_NOMEM) return st;
        same = st == MFT_OK && si.stable;
    }
    if (same) {
        info->res_norm = in.res_norm;
        info->step_norm = in.step_norm;
        w->stuck = 0;
        return 1;
    }
    memcpy(x, ps->x, sizeof(double) * (size_t)nx);
    memcpy(w->d0, ps->d0, sizeof(double) * (size_t)M->nq);
    w->stuck = stuck;
    st = mft__nws_residual(M, load, x, w->r, w->J, w);
    return st == MFT_OK ? 0 : st;
}

/* mft_newton with a pseudo-transient run state ps (NULL: none): a relaxation
 * (opts->relax = 1) that uses its budget saves into it; with ps->it > 0 the
 * fallback relaxation of a Newton run resumes it (the caller's first
 * relaxation from the same start point) instead of starting again. */
static mft_result mft__newton_ps(const mft_model *M, const mft_load *load, double *x, const mft_newton_opts *opts,
                                 mft_solve_info *info, void *work, mft__ptc *ps, int snap_iter);

MFT__DEF mft_result mft_newton(const mft_model *M, const mft_load *load, double *x, const mft_newton_opts *opts,
                               mft_solve_info *info, void *work)
{
    return mft__newton_ps(M, load, x, opts, info, work, NULL, 0);
}

static mft_result mft__newton_ps(const mft_model *M, const mft_load *load, double *x, const mft_newton_opts *opts,
                                 mft_solve_info *info, void *work, mft__ptc *ps, int snap_iter)
{
    mft_newton_opts o;
    mft_solve_info dummy;
    mft__nws w;
    int nx, st, i, band;
    void *mem = work;
    if (!info) info = &dummy;
    memset(info, 0, sizeof *info);
    if (!M || !x) return (mft_result)(info->status = mft__fail(info->msg, MFT_ERR_ARG, "mft_newton: %s is NULL", M ? "x" : "model"));
    if (opts) o = *opts; else memset(&o, 0, sizeof o);
    st = mft__newton_resolve(&o, "opts->", info->msg);
    if (st != MFT_OK) return (mft_result)(info->status = st);
    st = mft__load_check(load, "load->", info->msg);
    if (st != MFT_OK) return (mft_result)(info->status = st);
    nx = mft_model_nx(M, load ? load->control : MFT_CONTROL_FORCE);
    if (nx < 0) return (mft_result)(info->status = mft__fail(info->msg, MFT_ERR_ARG, "mft_newton: model is not initialised (model->N = %d)", M->N));
    band = mft__use_band(o.solver, M->N);
    /* above MFT_DENSE_WS_MAX_N a workspace of mft_newton_workspace_size(nx)
     * bytes fits the structured path only: a dense solve allocates its own */
    if (work && !band && M->N > MFT_DENSE_WS_MAX_N) { work = NULL; mem = NULL; }
    if (!mem) {
        mem = MFT_MALLOC(mft_newton_workspace_size_solver(nx, o.solver), M->alloc_ctx);
        if (!mem) return (mft_result)(info->status = mft__fail(info->msg, MFT_ERR_NOMEM, "mft_newton: workspace allocation failed"));
    }
    if (band) {
        st = mft__nws_layout_band(&w, mem, M, load ? load->control : MFT_CONTROL_FORCE);
        if (st != MFT_OK) { if (!work) MFT_FREE(mem, M->alloc_ctx); info->status = st; return (mft_result)st; }
    } else mft__nws_layout(&w, mem, nx);
    if (snap_iter > 0) { w.window = mft__qs_window(snap_iter); w.fin_iter = snap_iter; }
    if (o.relax) {
        info->relaxed = 1;
        st = mft__newton_run(M, load, x, nx, &o, 1, &w, info, ps);
        MFT_RELAX_TRACE("relax", st, info->iterations);
    } else {
        int it0;
        memcpy(w.x0, x, sizeof(double) * (size_t)nx); /* keep the start for the fallback */
        st = mft__newton_run(M, load, x, nx, &o, 0, &w, info, NULL);
        MFT_RELAX_TRACE("newton", st, info->iterations);
        if (st != MFT_OK && st != MFT_ERR_NONFINITE && !o.no_fallback) {
            /* relax from the start point (or go on with ps's relaxation) */
            memcpy(x, w.x0, sizeof(double) * (size_t)nx);
            info->relaxed = 1;
            o.max_iter = o.max_iter > MFT_NEWTON_MAX_ITER / 4 ? MFT_NEWTON_MAX_ITER : 4 * o.max_iter;
            it0 = info->iterations;
            st = mft__newton_run(M, load, x, nx, &o, 1, &w, info, ps);
            MFT_RELAX_TRACE("fallback", st, info->iterations - it0);
            (void)it0;
        }
    }
    /* a relaxation that ended stuck, in a model with a two-ended connector
     * gap (face gaps; never under Eq. 15), is finished by Newton (mft__relax_finish);
     * one that used its budget without a cycle under mft_relax_stable (ps
     * saved for resumption) waits for the retry, which goes on with it */
    if (st == MFT_ERR_NOT_CONVERGED && info->relaxed && w.stuck && mft__has_two_ended_gap(M) &&
        !(ps && o.relax && ps->it > 0 && ps->cyc == 0))
        st = mft__relax_finish(M, load, x, nx, &o, &w, info);
    for (i = 0; i < nx; ++i) if (!mft__finite(x[i])) st = MFT_ERR_NONFINITE;
    if (!work) MFT_FREE(mem, M->alloc_ctx);
    if (st == MFT_OK) info->msg[0] = 0;
    if (st == MFT_ERR_NOT_CONVERGED && !info->msg[0])
        (void)mft__fail(info->msg, st, "Newton: not converged in opts->max_iter = %d iterations (residual %.3g, tol_res %.3g)",
                        o.max_iter, info->res_norm, o.tol_res);
    else if (st != MFT_OK && !info->msg[0]) (void)mft__fail(info->msg, st, "Newton: %s", mft_result_string(st));
    info->status = st;
    return (mft_result)st;
}

/* Linear solves with the Jacobian at x (docs/MODEL.md "structured solve"). */
MFT__DEF mft_result mft_jacobian_solve_bordered(const mft_model *M, const mft_load *load, const double *x, int solver,
                                                const double *rhs, const double *c, const double *d, double e, double g,
                                                double *dx, double *ds)
{
    int control = load ? load->control : MFT_CONTROL_FORCE, nx, i, st, band;
    mft__nws w;
    void *mem;
    if (!M || !x || !rhs || !dx || ((c || d) && !(c && d && ds))) return MFT_ERR_ARG;
    if (solver < MFT_SOLVER_LU || solver > MFT_SOLVER_DENSE_LU) return MFT_ERR_ARG;
#ifndef MFT_USE_LAPACKE
    if (solver == MFT_SOLVER_LAPACK_LU || solver == MFT_SOLVER_LAPACK_CHOL) return MFT_ERR_UNSUPPORTED;
#endif
    nx = mft_model_nx(M, control);
    band = mft__use_band(solver, M->N);
    mem = MFT_MALLOC(mft_newton_workspace_size_solver(nx, solver), M->alloc_ctx);
    if (!mem) return MFT_ERR_NOMEM;
    if (band) st = mft__nws_layout_band(&w, mem, M, control);
    else { mft__nws_layout(&w, mem, nx); st = MFT_OK; }
    if (st == MFT_OK) st = mft__nws_residual(M, load, x, w.r, w.J, &w);
    if (st == MFT_OK && band) {
        st = mft__band_factor(&w.L, w.J, w.rs, w.cs, w.piv);
        if (st == MFT_OK) {
            mft__band_fsolve(&w.L, w.J, w.rs, w.cs, w.piv, rhs, 1.0, dx, w.re);
            if (c) mft__band_fsolve(&w.L, w.J, w.rs, w.cs, w.piv, c, 1.0, w.dx, w.re);
        }
    } else if (st == MFT_OK) {
        /* dense: one solve per right-hand side (the dense kernels factor and
         * solve together) */
        memcpy(w.A, w.J, sizeof(double) * (size_t)nx * (size_t)nx);
        for (i = 0; i < nx; ++i) w.xt[i] = -rhs[i];
        st = mft__linsolve(solver, nx, w.A, w.xt, dx, &w, 1e-12);
        if (st == MFT_OK && c) {
            memcpy(w.A, w.J, sizeof(double) * (size_t)nx * (size_t)nx);
            for (i = 0; i < nx; ++i) w.xt[i] = -c[i];
            st = mft__linsolve(solver, nx, w.A, w.xt, w.dx, &w, 1e-12);
        }
    }
    if (st == MFT_OK && c) {
        /* block elimination of the border: ds = (g - d.y) / (e - d.z),
         * dx = y - z ds with y = J^-1 rhs, z = J^-1 c */
        double dy = 0.0, dz = 0.0;
        for (i = 0; i < nx; ++i) { dy += d[i] * dx[i]; dz += d[i] * w.dx[i]; }
        if (!(fabs(e - dz) > 0.0)) st = MFT_ERR_SINGULAR;
        else {
            *ds = (g - dy) / (e - dz);
            for (i = 0; i < nx; ++i) dx[i] -= w.dx[i] * *ds;
        }
    }
    for (i = 0; st == MFT_OK && i < nx; ++i) if (!mft__finite(dx[i])) st = MFT_ERR_NONFINITE;
    MFT_FREE(mem, M->alloc_ctx);
    return (mft_result)st;
}
MFT__DEF mft_result mft_jacobian_solve(const mft_model *M, const mft_load *load, const double *x, int solver,
                                       const double *rhs, double *dx)
{
    return mft_jacobian_solve_bordered(M, load, x, solver, rhs, NULL, NULL, 0.0, 0.0, dx, NULL);
}

/* 12 >>stability */
MFT__DEF size_t mft_stability_workspace_size(int nx)
{
    size_t n = (size_t)nx;
    return sizeof(double) * (5 * n * n + 4 * n) + 64;
}

static int mft__contact_active(double w, double lam) { return lam > w; }

/* Does Cholesky succeed on G - s I (n x n)? L: n * n doubles of scratch. */
static int mft__chol_shift_ok(int n, const double *G, double s, double *L)
{
    int i, j;
    for (i = 0; i < n; ++i)
        for (j = 0; j <= i; ++j) L[i * n + j] = G[i * n + j] - (i == j ? s : 0.0);
    return mft__chol_factor(n, L);
}

/* The rank test of the null space: the nonzero eigenvalues of A^T A (nq x
 * nq) are those of A A^T (na x na, into G); A (na x nq) has full row rank
 * when all na exceed 1e-10 max(1, largest), the threshold on A^T A below.
 * The rows of A are unit vectors or zero, so the largest lies in [t / na, t]
 * (t = trace G) and the threshold in [1e-10 max(1, t / na), 1e-10 max(1, t)]:
 * Cholesky of G shifted by twice the top of that range decides "full rank",
 * of G shifted by half its bottom "not full rank" (rounding in either, and
 * in the eigenvalues, is ~1e-15 t, far inside those margins); only in
 * between are the eigenvalues computed. G: 2 na^2 doubles. */
static int mft__full_row_rank(int na, int nq, const double *A, double *G, double *ev)
{
    int i, j, k;
    double amax = 0.0, t = 0.0;
    if (na == 0) return 1;
    if (na >= nq) return 0;
    if (nq <= 64 && na <= 64) {
        /* over the entries both rows have: the terms left out are zeros, and
         * a sum from +0 that adds a zero stays what it was */
        unsigned long long m[64], b;
        for (i = 0; i < na; ++i) m[i] = mft__nz_mask(A + (size_t)i * nq, nq);
        for (i = 0; i < na; ++i)
            for (j = i; j < na; ++j) {
                double s = 0.0;
                for (b = m[i] & m[j]; b; b &= b - 1) { k = mft__ctz64(b); s += A[i * nq + k] * A[j * nq + k]; }
                G[i * na + j] = G[j * na + i] = s;
            }
    } else
        for (i = 0; i < na; ++i)
            for (j = i; j < na; ++j) { /* symmetric: the same products either way */
                double s = 0.0;
                for (k = 0; k < nq; ++k) s += A[i * nq + k] * A[j * nq + k];
                G[i * na + j] = G[j * na + i] = s;
            }
    for (i = 0; i < na; ++i) t += G[i * na + i];
    if (mft__chol_shift_ok(na, G, 2e-10 * (t > 1.0 ? t : 1.0), G + (size_t)na * na)) return 1;
    if (!mft__chol_shift_ok(na, G, 0.5e-10 * (t / na > 1.0 ? t / na : 1.0), G + (size_t)na * na)) return 0;
    if (mft_sym_eig(na, G, ev, NULL) != MFT_OK) return 0;
    for (i = 0; i < na; ++i) if (fabs(ev[i]) > amax) amax = fabs(ev[i]);
    return ev[0] > 1e-10 * (amax > 1.0 ? amax : 1.0);
}

/* Null space of A (na x nq, full row rank, destroyed) by Householder QR of
 * A^T = H_0 ... H_{na-1} R: Z (nq x (nq - na), row stride nq) = the last
 * nq - na columns of that product. beta: na doubles. Returns nq - na. */
static int mft__null_qr(int na, int nq, double *A, double *beta, double *Z)
{
    int i, j, k, nz = nq - na;
    for (k = 0; k < na; ++k) {
        double *v = A + (size_t)k * nq, sig = 0.0, x0 = v[k], al;
        for (j = k + 1; j < nq; ++j) sig += v[j] * v[j];
        if (sig == 0.0 && x0 >= 0.0) { beta[k] = 0.0; continue; }
        al = x0 >= 0.0 ? -sqrt(x0 * x0 + sig) : sqrt(x0 * x0 + sig);
        v[k] = x0 - al;
        beta[k] = 2.0 / (v[k] * v[k] + sig);
        for (i = k + 1; i < na; ++i) { /* H_k on the later rows */
            double *w = A + (size_t)i * nq, s = 0.0;
            for (j = k; j < nq; ++j) s += v[j] * w[j];
            s *= beta[k];
            for (j = k; j < nq; ++j) w[j] -= s * v[j];
        }
    }
    for (i = 0; i < nq; ++i)
        for (j = 0; j < nz; ++j) Z[i * nq + j] = i == na + j ? 1.0 : 0.0;
    for (k = na - 1; k >= 0; --k) {
        const double *v = A + (size_t)k * nq;
        if (beta[k] == 0.0) continue;
        for (j = 0; j < nz; ++j) {
            double s = 0.0;
            for (i = k; i < nq; ++i) s += v[i] * Z[i * nq + j];
            s *= beta[k];
            for (i = k; i < nq; ++i) Z[i * nq + j] -= s * v[i];
        }
    }
    return nz;
}

/* The constrained reduced Hessian of J (nx x nx, row-major, its q block the
 * Hessian of the Lagrangian): the constraint gradients are the q parts of
 * the columns rows[0..na-1] (>= nq) of J, each in the scaled coordinates sc
 * (nq, NULL: none) and normalised; the null space Z of the active rows from
 * a Householder QR of their transpose when they have full rank (rank test on
 * A A^T), else from the eigenvectors of A^T A; the eigenvalues of
 * Z^T S H S Z into info (ndof, stable, min_eig, eig) and, if dir, S Z v0 (v0
 * the eigenvector of the smallest, or with nearest of the one nearest zero:
 * the critical mode at a branch point on an unstable branch). work: 4 nx^2
 * + 2 nx doubles. One mechanism for mft_stability and the continuation. */
static int mft__reduced_hessian(int nx, int nq, const double *J, const int *rows, int na, const double *sc,
                                int nearest, mft_stability_info *info, double *dir, double *work)
{
    int i, j, k, nz = 0, iv = 0;
    double *A = work, *AtA = A + (size_t)nx * nx, *V = AtA + (size_t)nx * nx, *Z = V + (size_t)nx * nx;
    double *r = Z + (size_t)nx * nx, *ev = r + nx, amax = 0.0;
#define MFT__SC(i) (sc ? sc[i] : 1.0)
    for (k = 0; k < na; ++k) {
        double nrm = 0.0;
        for (j = 0; j < nq; ++j) { A[k * nq + j] = J[j * nx + rows[k]] * MFT__SC(j); nrm += A[k * nq + j] * A[k * nq + j]; }
        nrm = sqrt(nrm);
        if (nrm > 0.0) for (j = 0; j < nq; ++j) A[k * nq + j] /= nrm;
    }
    if (mft__full_row_rank(na, nq, A, AtA, ev)) nz = mft__null_qr(na, nq, A, r, Z);
    else {
        for (i = 0; i < nq; ++i)
            for (j = 0; j < nq; ++j) {
                double s = 0.0;
                for (k = 0; k < na; ++k) s += A[k * nq + i] * A[k * nq + j];
                AtA[i * nq + j] = s;
            }
        mft_sym_eig(nq, AtA, ev, V);
        for (i = 0; i < nq; ++i) if (fabs(ev[i]) > amax) amax = fabs(ev[i]);
        for (i = 0; i < nq; ++i)
            if (ev[i] <= 1e-10 * (amax > 1.0 ? amax : 1.0)) {
                for (j = 0; j < nq; ++j) Z[j * nq + nz] = V[j * nq + i];
                ++nz;
            }
    }
    info->ndof = nz;
    if (nz == 0) { info->stable = 1; info->min_eig = HUGE_VAL; return MFT_OK; }
    /* reduced Hessian Z^T (S H S) Z, H = Hessian of the Lagrangian (the q block of J) */
    for (i = 0; i < nq; ++i) {
        /* over the non-zeros of row i of H (the same sums: the terms left
         * out are zeros) */
        double *ai = A + (size_t)i * nz;
        for (j = 0; j < nz; ++j) ai[j] = 0.0;
        for (k = 0; k < nq; ++k) {
            double f;
            if (J[i * nx + k] == 0.0) continue;
            f = MFT__SC(i) * J[i * nx + k] * MFT__SC(k);
            for (j = 0; j < nz; ++j) ai[j] += f * Z[k * nq + j];
        }
    }
    for (i = 0; i < nz; ++i)
        for (j = 0; j < nz; ++j) {
            double s = 0.0;
            for (k = 0; k < nq; ++k) s += Z[k * nq + i] * A[k * nz + j];
            AtA[i * nz + j] = s;
        }
    for (i = 0; i < nz; ++i)
        for (j = i + 1; j < nz; ++j) { double m = 0.5 * (AtA[i * nz + j] + AtA[j * nz + i]); AtA[i * nz + j] = AtA[j * nz + i] = m; }
    /* the vectors only for dir (QL gives the same eigenvalues with or without them) */
    mft_sym_eig(nz, AtA, ev, dir ? V : NULL);
    for (i = 0; i < nz && i < 4 * MFT_MAX_MODULES; ++i) info->eig[i] = ev[i];
    info->min_eig = ev[0];
    {
        double emax = fabs(ev[nz - 1]) > fabs(ev[0]) ? fabs(ev[nz - 1]) : fabs(ev[0]);
        info->stable = ev[0] > 1e-9 * (emax > 0.0 ? emax : 1.0);
    }
    if (nearest) for (i = 1; i < nz; ++i) if (fabs(ev[i]) < fabs(ev[iv])) iv = i;
    if (dir)
        for (i = 0; i < nq; ++i) {
            double s = 0.0;
            for (k = 0; k < nz; ++k) s += Z[i * nq + k] * V[k * nz + iv];
            dir[i] = MFT__SC(i) * s;
        }
#undef MFT__SC
    if (!mft__finite(info->min_eig)) return MFT_ERR_NONFINITE;
    return MFT_OK;
}

/* mft_stability; with nearest, dir is the mode nearest zero (above). Jx
 * (NULL: evaluated here) is mft_residual's Jacobian at (load, x) when the
 * caller has it; active (may be NULL) gets the mask of the active contacts
 * (bit k: contact multiplier k, k < 64). */
static int mft__stability_at(const mft_model *M, const mft_load *load, const double *x, const double *Jx,
                             mft_stability_info *info, double *dir, int nearest, unsigned long long *active, void *work)
{
    int nx, nq, i, k, na = 0, disp, st, rows[MFT_STATE_MAX_X + 1];
    double *r, *sc;
    const double *J;
    void *mem = work;
    if (!M || !x || !info || mft_model_nx(M, MFT_CONTROL_FORCE) < 0 || mft__load_check(load, "", NULL) != MFT_OK)
        return MFT_ERR_ARG;
    memset(info, 0, sizeof *info);
    nq = M->nq;
    disp = load && load->control == MFT_CONTROL_DISP;
    nx = mft_model_nx(M, disp ? MFT_CONTROL_DISP : MFT_CONTROL_FORCE);
    if (!mem) { mem = MFT_MALLOC(mft_stability_workspace_size(nx), M->alloc_ctx); if (!mem) return MFT_ERR_NOMEM; }
    /* J, then the core's 4 nx^2 + 2 nx, then r and sc */
    r = (double *)mem + (size_t)5 * nx * nx + 2 * (size_t)nx; sc = r + nx;
    if (active) *active = 0ULL;
    if (Jx) J = Jx;
    else if (mft_residual(M, load, x, r, (double *)mem) != MFT_OK) { if (!work) MFT_FREE(mem, M->alloc_ctx); return MFT_ERR_NONFINITE; }
    else J = (const double *)mem;
    /* coordinate scaling (the Hessian diagonal): inertia is invariant, the
     * rank decisions are better conditioned (u is ~1/H1 times stiffer). */
    {
        /* floor relative to the largest diagonal: a coordinate the energy does
         * not see directly (u of a module, held only by g_C, g_F) has a zero
         * diagonal, and an absolute floor scaled it by 1e6, which made the
         * constraint rows nearly dependent and the null space too large */
        double dmax = 0.0;
        for (i = 0; i < nq; ++i) if (fabs(J[i * nx + i]) > dmax) dmax = fabs(J[i * nx + i]);
        if (!(dmax > 0.0)) dmax = 1.0;
        for (i = 0; i < nq; ++i) { double d = fabs(J[i * nx + i]); sc[i] = 1.0 / sqrt(d > 1e-6 * dmax ? d : 1e-6 * dmax); }
    }
    /* active constraint rows: g_C, g_F, active contacts, end constraint */
    for (k = 0; k < nx - nq; ++k) {
        int row = nq + k, use;
        if (k < M->nmu) use = 1;
        else if (k < M->nmu + M->nlam) {
            mft__sc w;
            if (mft__contact_off(M, k - M->nmu)) continue;
            mft__contact_gap(M, x, k - M->nmu, &w);
            use = mft__contact_active(w.v, x[row]);
            if (use) info->nactive++;
            if (use && active && k - M->nmu < 64) *active |= 1ULL << (k - M->nmu);
        } else use = 1;
        if (use) rows[na++] = row;
    }
    st = mft__reduced_hessian(nx, nq, J, rows, na, sc, nearest, info, dir, (double *)mem + (size_t)nx * nx);
    if (!work) MFT_FREE(mem, M->alloc_ctx);
    return st;
}

MFT__DEF mft_result mft_stability(const mft_model *M, const mft_load *load, const double *x,
                                  mft_stability_info *info, double *dir, void *work)
{
    return (mft_result)mft__stability_at(M, load, x, NULL, info, dir, 0, NULL, work);
}

static int mft__strip_open(const mft_law *law, const double *wa, const double *wb, const double *L, int np)
{
    double op = 0.0, cl = 0.0, f[3];
    int p;
    for (p = 0; p < np; ++p) {
        mft_strip_phase_fractions(law, wa[p], wb[p], f);
        cl += L[p] * f[0];
        op += L[p] * f[2];
    }
    return op > cl;
}

MFT__DEF int mft_fold_states(const mft_model *M, const double *q, int *bits)
{
    int m, nb = 0;
    if (!M || !q || !bits || mft_model_nx(M, MFT_CONTROL_FORCE) < 0) return MFT_ERR_ARG;
    for (m = M->N - 1; m >= 0; --m) {
        double w[2], L = M->a;
        mft_module_elongations(M, q, m, w);
        bits[nb++] = mft__strip_open(&M->helic[m], &w[0], &w[1], &L, 1);
        if (m > 0) {
            mft__sc wa[2], wb[2];
            double Lp[2], a[2], b[2];
            int np = mft__connector_pairs(M, q, m - 1, wa, wb, Lp), p;
            for (p = 0; p < np; ++p) { a[p] = wa[p].v; b[p] = wb[p].v; }
            bits[nb++] = mft__strip_open(&M->circ[m - 1], a, b, Lp, np);
        }
    }
    return nb;
}

static double mft__open_phase(const mft_law *law)
{
    double w[MFT_LAW_MAX_SEG];
    int n = mft_law_stable_phases(law, w, MFT_LAW_MAX_SEG), i;
    for (i = n - 1; i >= 0; --i) if (w[i] > 0.0) return w[i];
    return 0.0;
}

MFT__DEF mft_result mft_state_guess(const mft_model *M, const int *bits, double open_scale, double *x)
{
    int nx = mft_model_nx(M, MFT_CONTROL_FORCE), m, b = 0, k;
    if (!M || !bits || !x || nx < 0) return MFT_ERR_ARG;
    if (!mft__in(open_scale, 0.0, 1e6)) return MFT_ERR_ARG; /* 0 = default 1 */
    if (open_scale == 0.0) open_scale = 1.0;
    memset(x, 0, sizeof(double) * (size_t)nx);
    for (m = M->N - 1; m >= 0; --m) {
        int hb = bits[b++], sg = M->sig[m];
        double ws = mft__open_phase(&M->helic[m]) * open_scale;
        if (hb && ws > 0.0) {
            if (M->kin == MFT_KIN_LITERAL) {
                /* wa ~ -(H sb + l cb) al1 on the manifold; refine al1 by secant steps */
                double al = -ws / (M->H * M->sb + M->l * M->cb), T0 = M->l * M->cb + M->H * M->sb;
                int it;
                for (it = 0; it < 30; ++it) {
                    double u, c2, al2, w[2], dw, alp = al * 1.0001 + 1e-9, up, c2p, al2p, wp[2];
                    u = (T0 - (M->l * cos(M->beta - al) + M->H * sin(M->beta - al))) / M->cb;
                    c2 = M->cb - u * M->cb / M->l; if (c2 > 1.0) c2 = 1.0; if (c2 < -1.0) c2 = -1.0;
                    al2 = M->beta - acos(c2);
                    x[MFT__IU(m)] = u; x[MFT__IP1(m)] = sg * al; x[MFT__IP2(m)] = sg * al2;
                    mft_module_elongations(M, x, m, w);
                    up = (T0 - (M->l * cos(M->beta - alp) + M->H * sin(M->beta - alp))) / M->cb;
                    c2p = M->cb - up * M->cb / M->l; if (c2p > 1.0) c2p = 1.0; if (c2p < -1.0) c2p = -1.0;
                    al2p = M->beta - acos(c2p);
                    x[MFT__IU(m)] = up; x[MFT__IP1(m)] = sg * alp; x[MFT__IP2(m)] = sg * al2p;
                    mft_module_elongations(M, x, m, wp);
                    dw = (wp[1] - w[1]) / (alp - al);
                    x[MFT__IU(m)] = u; x[MFT__IP1(m)] = sg * al; x[MFT__IP2(m)] = sg * al2;
                    if (dw == 0.0 || fabs(w[1] - ws) < 1e-12) break;
                    al -= (w[1] - ws) / dw;
                    if (al > 0.0) al = -1e-6;
                    if (al < -1.2) al = -1.2;
                }
            } else {
                /* [w0; wa] = [[-H1 sb, -H2 sb], [-(H sb + l cb), l cb]] [al1; al2] */
                double a11 = -M->H1 * M->sb, a12 = -M->H2 * M->sb, a21 = -(M->H * M->sb + M->l * M->cb),
                       a22 = M->l * M->cb, det = a11 * a22 - a12 * a21;
                x[MFT__IP1(m)] = sg * ws * (a22 - a12) / det;
                x[MFT__IP2(m)] = sg * ws * (a11 - a21) / det;
            }
        }
        if (m > 0) {
            int cbit = bits[b++];
            double wc = mft__open_phase(&M->circ[m - 1]);
            x[MFT__IG(M, m - 1)] = (cbit && wc > 0.0) ? wc : 0.0;
        }
    }
    /* the helical openings tilt the faces a connector meets: shift each gamma so
     * that the connector's least-open end starts on its prescribed branch
     * (angles are final now, Eq. 15 is linear in gamma) */
    for (k = 0; k + 1 < M->N; ++k) {
        double w[4], mn;
        int np = mft_connector_elongations(M, x, k, w), p;
        mn = w[0];
        for (p = 0; p < 2 * np; ++p) if (w[p] < mn) mn = w[p];
        x[MFT__IG(M, k)] += x[MFT__IG(M, k)] - mn;
    }
    for (k = 0; k < M->nlam; ++k) x[M->nq + M->nmu + k] = mft__contact_off(M, k) ? 0.0 : M->eps;
    return MFT_OK;
}

MFT__DEF mft_result mft_state_label(const int *bits, int nbits, char *buf)
{
    static const char hex[] = "0123456789ABCDEF";
    int nd, d, pad;
    if (!buf || nbits < 0 || nbits > 64 || (nbits > 0 && !bits)) return MFT_ERR_ARG;
    nd = (nbits + 3) / 4; pad = 4 * nd - nbits;
    for (d = 0; d < nd; ++d) {
        int v = 0, b;
        for (b = 0; b < 4; ++b) {
            int pos = 4 * d + b - pad; /* leading zeros first */
            v = 2 * v + (pos >= 0 ? (bits[pos] != 0) : 0);
        }
        buf[d] = hex[v];
    }
    buf[nd] = 0;
    return MFT_OK;
}

/* 13 >>quasistatic */
/* One history mechanism behind both drivers (mft_history, mft_dyn_history):
 * cap records of rec_size bytes, then each record's arrays of doubles; the
 * layout names the record type for messages, the size of its struct and
 * where its array pointers sit. Sizing, checking, carving a buffer,
 * allocating, freeing and the CSV columns of the coordinates are here once. */
typedef struct mft__hist_layout {
    const char *who;      /* public name of the history type, for messages */
    size_t      rec_size; /* sizeof the record struct                      */
    int         narr;     /* arrays per record (x, [v,] nodes)             */
    size_t      off[3];   /* offsetof(record, array pointer)                */
    size_t      len[3];   /* doubles per array                              */
} mft__hist_layout;

static size_t mft__hist_bytes(const mft__hist_layout *L, int cap)
{
    size_t per = L->rec_size;
    int a;
    for (a = 0; a < L->narr; ++a) per += sizeof(double) * L->len[a];
    return (size_t)cap * per + 16;
}

/* the arguments of an init or alloc: model, control, cap */
static mft_result mft__hist_check(const mft__hist_layout *L, const mft_model *M, int control, int cap, char *msg)
{
    if (!M) return mft__fail(msg, MFT_ERR_ARG, "%s_init: model is NULL", L->who);
    if (mft_model_nx(M, control) < 0)
        return mft__fail(msg, MFT_ERR_ARG, "%s_init: control = %d (or the model is not initialised)", L->who, control);
    if (cap < 1) return mft__fail(msg, MFT_ERR_ARG, "%s_init: cap = %d must be >= 1", L->who, cap);
    return MFT_OK;
}

/* Carve buf into cap zeroed records whose array pointers are set; *recs =
 * the first record (cap >= 1 checked by the caller). */
static mft_result mft__hist_carve(const mft__hist_layout *L, int cap, void *buf, size_t bytes, char *msg, void **recs)
{
    char *p = (char *)buf, *arr;
    int i, a;
    if (!buf) return mft__fail(msg, MFT_ERR_ARG, "%s_init: buf is NULL", L->who);
    if (bytes < mft__hist_bytes(L, cap))
        return mft__fail(msg, MFT_ERR_NOMEM, "%s_init: %lu bytes given, %s_size says %lu", L->who,
                         (unsigned long)bytes, L->who, (unsigned long)mft__hist_bytes(L, cap));
    memset(p, 0, L->rec_size * (size_t)cap);
    arr = p + L->rec_size * (size_t)cap;
    for (i = 0; i < cap; ++i)
        for (a = 0; a < L->narr; ++a) {
            double *d = (double *)(void *)arr;
            memcpy(p + L->rec_size * (size_t)i + L->off[a], &d, sizeof d);
            arr += sizeof(double) * L->len[a];
        }
    *recs = p;
    return MFT_OK;
}

/* Storage for an alloc from the model's allocator (NULL and a message when
 * the arguments are bad or memory is short). */
static void *mft__hist_mem(const mft__hist_layout *L, const mft_model *M, int control, int cap, char *msg,
                           mft_result *st)
{
    void *mem;
    if ((*st = mft__hist_check(L, M, control, cap, msg)) != MFT_OK) return NULL;
    mem = MFT_MALLOC(mft__hist_bytes(L, cap), M->alloc_ctx);
    if (!mem) *st = mft__fail(msg, MFT_ERR_NOMEM, "%s_alloc: %lu bytes", L->who, (unsigned long)mft__hist_bytes(L, cap));
    return mem;
}

/* After the init into mem: keep mem as owned storage (freed later with
 * ctx), or give it back. */
static mft_result mft__hist_own(mft_result st, void *ctx, void *mem, void **owned, void **owned_ctx)
{
    if (st != MFT_OK) { if (mem) MFT_FREE(mem, ctx); return st; }
    *owned = mem;
    *owned_ctx = ctx;
    return MFT_OK;
}

/* CSV: the fixed columns, then the nq coordinates named u<m>, phi1_<m>,
 * phi2_<m>, gamma<j> and, with_v, their velocities (prefix v_). */
static FILE *mft__hist_csv_open(const char *path, const char *fixed, const mft_model *M, int with_v)
{
    FILE *f = fopen(path, "w");
    int m, k;
    if (!f) return NULL;
    fputs(fixed, f);
    for (k = 0; k <= with_v; ++k) {
        const char *p = k ? "v_" : "";
        for (m = 0; m < M->N; ++m) fprintf(f, ",%su%d,%sphi1_%d,%sphi2_%d", p, m, p, m, p, m);
        for (m = 0; m + 1 < M->N; ++m) fprintf(f, ",%sgamma%d", p, m);
    }
    fputc('\n', f);
    return f;
}
static void mft__csv_vec(FILE *f, const double *v, int n)
{
    int i;
    for (i = 0; i < n; ++i) fprintf(f, ",%.12g", v[i]);
}
static mft_result mft__file_close(FILE *f)
{
    int bad = ferror(f) != 0;
    bad |= fclose(f) != 0;
    return bad ? MFT_ERR_IO : MFT_OK;
}

static void mft__hist_layout_qs(const mft_model *M, int control, mft__hist_layout *L)
{
    int nx = mft_model_nx(M, control);
    memset(L, 0, sizeof *L);
    L->who = "mft_history";
    L->rec_size = sizeof(mft_record);
    L->narr = 2;
    L->off[0] = offsetof(mft_record, x);
    L->off[1] = offsetof(mft_record, nodes);
    L->len[0] = nx > 0 ? (size_t)nx : 0;
    L->len[1] = nx > 0 ? (size_t)M->N * MFT_NODES * 2 : 0;
}

MFT__DEF size_t mft_history_size(const mft_model *M, int control, int cap)
{
    mft__hist_layout L;
    if (mft_model_nx(M, control) < 0 || cap < 1) return 0; /* NULL model, bad control or cap */
    mft__hist_layout_qs(M, control, &L);
    return mft__hist_bytes(&L, cap);
}

MFT__DEF mft_result mft_history_init(mft_history *h, const mft_model *M, int control, int cap, void *buf, size_t bytes)
{
    mft__hist_layout L;
    void *recs = NULL;
    mft_result st;
    if (!h) return MFT_ERR_ARG;
    memset(h, 0, sizeof *h);
    mft__hist_layout_qs(M, control, &L);
    if ((st = mft__hist_check(&L, M, control, cap, h->msg)) != MFT_OK) return st;
    if ((st = mft__hist_carve(&L, cap, buf, bytes, h->msg, &recs)) != MFT_OK) return st;
    h->rec = (mft_record *)recs;
    h->cap = cap; h->nx = mft_model_nx(M, control); h->N = M->N; h->failed_step = -1;
    return MFT_OK;
}

MFT__DEF mft_result mft_history_alloc(mft_history *h, const mft_model *M, int control, int cap)
{
    mft__hist_layout L;
    mft_result st;
    void *mem;
    if (!h) return MFT_ERR_ARG;
    memset(h, 0, sizeof *h);
    mft__hist_layout_qs(M, control, &L);
    mem = mft__hist_mem(&L, M, control, cap, h->msg, &st);
    if (st == MFT_OK) st = mft_history_init(h, M, control, cap, mem, mft__hist_bytes(&L, cap));
    return mft__hist_own(st, M ? M->alloc_ctx : NULL, mem, &h->owned, &h->alloc_ctx);
}

MFT__DEF void mft_history_free(mft_history *h)
{
    if (h && h->owned) MFT_FREE(h->owned, h->alloc_ctx);
    if (h) memset(h, 0, sizeof *h);
}

/* Scratch of one solve at a time, Newton or the stability test, for nx
 * unknowns (the drivers run them one after the other in one block). */
static size_t mft__solve_ws_size(int nx)
{
    size_t a = mft_newton_workspace_size(nx), b = mft_stability_workspace_size(nx);
    return mft__align16(a > b ? a : b);
}

static mft_result mft__reference_ws(const mft_model *M, int control, double *x, mft_solve_info *info, void *work);
MFT__DEF mft_result mft_reference(const mft_model *M, int control, double *x, mft_solve_info *info)
{
    return mft__reference_ws(M, control, x, info, NULL);
}

/* mft_reference with the Newton workspace (NULL: Newton allocates) */
static mft_result mft__reference_ws(const mft_model *M, int control, double *x, mft_solve_info *info, void *work)
{
    mft_load z;
    mft_newton_opts o = mft_newton_opts_default();
    int nx = mft_model_nx(M, control), k;
    if (!M || !x || nx < 0) {
        if (info) { memset(info, 0, sizeof *info); info->status = MFT_ERR_ARG; }
        return mft__fail(info ? info->msg : NULL, MFT_ERR_ARG, "mft_reference: %s", !M ? "model is NULL" : !x ? "x is NULL" : "control must be MFT_CONTROL_FORCE or MFT_CONTROL_DISP");
    }
    memset(&z, 0, sizeof z);
    memset(x, 0, sizeof(double) * (size_t)nx);
    for (k = 0; k < M->nlam; ++k) x[M->nq + M->nmu + k] = mft__contact_off(M, k) ? 0.0 : M->eps;
    /* under displacement control the end constraint is only activated after
     * the reference solve (S4); solve the force-controlled system here */
    k = mft_newton(M, &z, x, &o, info, work);
    if (control == MFT_CONTROL_DISP) x[nx - 1] = 0.0;
    return (mft_result)k;
}

static void mft__load_lerp(const mft_load *a, const mft_load *b, double t, mft_load *o)
{
    o->control = b->control;
    o->Fz = (1.0 - t) * a->Fz + t * b->Fz;
    o->Fs = (1.0 - t) * a->Fs + t * b->Fs;
    o->M = (1.0 - t) * a->M + t * b->M;
    o->uz = (1.0 - t) * a->uz + t * b->uz;
}

/* Fill a record; MFT_OK, or the code of a failed stability test (out of
 * memory) or of a non-finite output. */
static int mft__store(const mft_model *M, const mft_load *load, const double *x, int nx, double t,
                      const mft_solve_info *inf, mft_record *rec, int stab, void *work)
{
    rec->t = t;
    rec->load = *load;
    memcpy(rec->x, x, sizeof(double) * (size_t)nx);
    mft_energies_eval(M, load, x, &rec->e);
    mft_end_outputs(M, x, &rec->end);
    rec->end.reaction = load->control == MFT_CONTROL_DISP ? -x[nx - 1] : load->Fz;
    mft_global_nodes(M, x, rec->nodes);
    rec->iterations = inf->iterations;
    rec->relaxed = inf->relaxed;
    rec->stable = -1;
    if (stab) {
        mft_stability_info si;
        int st = mft_stability(M, load, x, &si, NULL, work);
        if (st == MFT_ERR_NOMEM) return st;
        if (st == MFT_OK) rec->stable = si.stable;
    }
    if (!mft__finite(rec->e.total) || !mft__finite(rec->end.uz) || !mft__finite(rec->end.theta)) return MFT_ERR_NONFINITE;
    return MFT_OK;
}

/* The one place where quasi-static options are resolved (NULL = defaults). */
static int mft__qs_resolve(mft_qs_opts *o, char *msg)
{
    int st;
    if (o->nsteps < 0 || o->nsteps > MFT_QS_MAX_STEPS)
        return mft__fail(msg, MFT_ERR_ARG, "opts->nsteps = %d: must lie in 0..%d (0 = default 40)", o->nsteps, MFT_QS_MAX_STEPS);
    if ((st = mft__load_check(&o->load_end, "opts->load_end.", msg)) != MFT_OK) return st;
    if ((st = mft__load_check(&o->load_start, "opts->load_start.", msg)) != MFT_OK) return st;
    if (o->load_start.control != MFT_CONTROL_FORCE && o->load_start.control != o->load_end.control)
        return mft__fail(msg, MFT_ERR_CONTROL, "opts->load_start.control differs from opts->load_end.control (the run uses load_end's)");
    if (o->stability != 0 && o->stability != 1)
        return mft__fail(msg, MFT_ERR_ARG, "opts->stability = %d: must be 0 or 1", o->stability);
    if ((st = mft__newton_resolve(&o->newton, "opts->newton.", msg)) != MFT_OK) return st;
    if (o->max_cuts < 0 || o->max_cuts > 60)
        return mft__fail(msg, MFT_ERR_ARG, "opts->max_cuts = %d: must lie in 0..60 (0 = default 10)", o->max_cuts);
    if (o->no_cut != 0 && o->no_cut != 1)
        return mft__fail(msg, MFT_ERR_ARG, "opts->no_cut = %d: must be 0 or 1", o->no_cut);
    if (o->nsteps == 0) o->nsteps = 40;
    if (o->max_cuts == 0) o->max_cuts = 10;
    return MFT_OK;
}

MFT__DEF mft_result mft_qs_opts_resolve(const mft_qs_opts *in, mft_qs_opts *out, char *msg)
{
    mft_qs_opts o;
    int st;
    if (msg) msg[0] = 0;
    if (!out) return mft__fail(msg, MFT_ERR_ARG, "mft_qs_opts_resolve: out is NULL");
    if (in) o = *in; else memset(&o, 0, sizeof o);
    if ((st = mft__qs_resolve(&o, msg)) != MFT_OK) return (mft_result)st;
    *out = o;
    return MFT_OK;
}

MFT__DEF mft_qs_opts mft_qs_opts_default(void)
{
    mft_qs_opts o;
    memset(&o, 0, sizeof o);
    (void)mft__qs_resolve(&o, NULL);
    return o;
}

/* The snap of a step cut to its floor (docs/MODEL.md §16): past a limit
 * point the state must travel to a distant branch, and the pseudo-transient
 * flow passes the ghost of the vanished equilibrium slowly (the residual
 * grows while the state escapes it, so the pseudo-time stays small): a
 * relaxation from the last converged state with MFT__QS_SNAP_ITER times the
 * Newton budget. x: in = the last converged state, out = the snapped one (or
 * unchanged on failure). */
#define MFT__QS_SNAP_ITER 200
static int mft__qs_snap(const mft_model *M, const mft_qs_opts *o, const mft_load *ld, double *x, const double *xprev,
                        int nx, void *work, mft_solve_info *inf)
{
    mft_newton_opts no = o->newton;
    int st;
    no.relax = 1;
    no.max_iter = no.max_iter > MFT_NEWTON_MAX_ITER / MFT__QS_SNAP_ITER ? MFT_NEWTON_MAX_ITER : MFT__QS_SNAP_ITER * no.max_iter;
    st = mft__newton_ps(M, ld, x, &no, inf, work, NULL, o->newton.max_iter);
    if (st == MFT_OK) st = mft__step_admissible(M, ld, x, xprev);
    if (st != MFT_OK) memcpy(x, xprev, sizeof(double) * (size_t)nx);
    return st;
}

/* Carry x from the equilibrium at load a to load b (loads lerped in t in
 * [0, 1]) with step cutting: a failed solve is retried from the last
 * converged state with half the step, down to 2^-max_cuts; each converged
 * part doubles the step again (up to the whole). *nsub: solves that
 * converged. On failure x is the last converged state. */
static int mft__qs_advance(const mft_model *M, const mft_qs_opts *o, const mft_load *a, const mft_load *b, double *x,
                           double *xprev, int nx, void *work, mft_solve_info *inf, int *nsub)
{
    double t = 0.0, dt = 1.0, floor_ = 1.0;
    int st = MFT_OK, cuts = o->no_cut ? 0 : o->max_cuts, k, guard = 0;
    for (k = 0; k < cuts; ++k) floor_ *= 0.5;
    *nsub = 0;
    while (t < 1.0 && guard++ < 1000000) {
        mft_load ld;
        double tt = t + dt > 1.0 - 1e-12 ? 1.0 : t + dt;
        mft__load_lerp(a, b, tt, &ld);
        memcpy(xprev, x, sizeof(double) * (size_t)nx);
        st = mft_newton(M, &ld, x, &o->newton, inf, work);
        /* a converged but inadmissible state is refused, not cut */
        if (st == MFT_OK && (st = mft__step_admissible(M, &ld, x, xprev)) != MFT_OK) {
            (void)mft__fail(inf->msg, st, "%s", mft_result_string(st));
            memcpy(x, xprev, sizeof(double) * (size_t)nx);
            return st;
        }
        if (st != MFT_OK) {
            memcpy(x, xprev, sizeof(double) * (size_t)nx);
            dt *= 0.5;
            if (dt < floor_ * (1.0 - 1e-12)) {
                /* at the floor under force control: a snap past a limit
                 * point (no equilibrium nearby at any smaller step), relaxed
                 * at the end load of the step with a long budget */
                if (o->newton.no_fallback || b->control != MFT_CONTROL_FORCE ||
                    mft__qs_snap(M, o, b, x, xprev, nx, work, inf) != MFT_OK)
                    return st;
                tt = 1.0;
                st = MFT_OK;
            } else continue;
        }
        ++*nsub;
        t = tt;
        dt = dt * 2.0 > 1.0 ? 1.0 : dt * 2.0; /* the cut undone */
    }
    return st;
}

MFT__DEF size_t mft_quasistatic_workspace_size(const mft_model *M, int control)
{
    int nx = mft_model_nx(M, control);
    if (nx < 0) return 0;
    /* the solves' block (16-byte aligned end), x, xprev */
    return mft__solve_ws_size(nx) + 2 * sizeof(double) * (size_t)nx;
}

MFT__DEF mft_result mft_quasistatic(const mft_model *M, const mft_qs_opts *opts, mft_history *h, void *ws)
{
    mft_qs_opts o;
    mft_solve_info inf;
    double *x, *xprev;
    int nx, st, s, nsub = 1;
    void *work;
    mft_load l0, lprev;
    if (!h) return MFT_ERR_ARG;
    h->msg[0] = 0;
    if (!M || !h->rec) return (mft_result)(h->status = mft__fail(h->msg, MFT_ERR_ARG, "mft_quasistatic: %s", !M ? "model is NULL" : "history not initialised (mft_history_alloc)"));
    if (opts) o = *opts; else memset(&o, 0, sizeof o);
    if ((st = mft__qs_resolve(&o, h->msg)) != MFT_OK) return (mft_result)(h->status = st);
    nx = mft_model_nx(M, o.load_end.control);
    if (nx != h->nx)
        return (mft_result)(h->status = mft__fail(h->msg, MFT_ERR_CONTROL, "mft_quasistatic: history holds %d unknowns, opts->load_end.control = %d needs %d (allocate it with the same control)", h->nx, o.load_end.control, nx));
    h->count = 0; h->status = MFT_OK; h->failed_step = -1;
    work = mft__ws_begin(ws, mft_quasistatic_workspace_size(M, o.load_end.control), M->alloc_ctx);
    if (!work) return (mft_result)(h->status = mft__fail(h->msg, MFT_ERR_NOMEM, "mft_quasistatic: workspace allocation failed"));
    x = (double *)(void *)((char *)work + mft__solve_ws_size(nx));
    xprev = x + nx;
    st = mft__reference_ws(M, o.load_end.control, x, &inf, work);
    if (st != MFT_OK) {
        h->status = st; h->failed_step = 0; mft__ws_end(ws, work, M->alloc_ctx);
        return mft__fail(h->msg, st, "reference state: %s", inf.msg);
    }
    l0 = o.load_start;
    l0.control = o.load_end.control;
    {
        /* record 0 is the equilibrium at load_start: carry the unloaded
         * reference there unless it already is one (under displacement
         * control the reference's own end displacement is the start) */
        mft_load z;
        double *r = xprev, rmax = 0.0, tol = o.newton.tol_res > 0.0 ? o.newton.tol_res : 1e-9;
        int i;
        memset(&z, 0, sizeof z);
        z.control = l0.control;
        if (z.control == MFT_CONTROL_DISP) { mft_end e; mft_end_outputs(M, x, &e); z.uz = e.uz; }
        /* an unloaded start is the reference itself (under displacement
         * control at its own end displacement, ~eps from 0) */
        if (l0.Fz == 0.0 && l0.Fs == 0.0 && l0.M == 0.0 && l0.uz == 0.0) l0 = z;
        if (mft_residual(M, &l0, x, r, NULL) != MFT_OK) rmax = HUGE_VAL;
        else for (i = 0; i < nx; ++i) if (fabs(r[i]) > rmax) rmax = fabs(r[i]);
        if (rmax > tol) {
            st = mft__qs_advance(M, &o, &z, &l0, x, xprev, nx, work, &inf, &nsub);
            if (st != MFT_OK) {
                h->status = st; h->failed_step = 0; mft__ws_end(ws, work, M->alloc_ctx);
                return mft__fail(h->msg, st, "carrying the reference to load_start: %s", inf.msg);
            }
        }
        if ((st = mft__store(M, &l0, x, nx, 0.0, &inf, &h->rec[h->count], o.stability, work)) != MFT_OK) {
            h->status = st; h->failed_step = 0; mft__ws_end(ws, work, M->alloc_ctx);
            return mft__fail(h->msg, st, "reference record: %s", mft_result_string(st));
        }
        h->rec[h->count++].substeps = nsub;
    }
    lprev = l0;
    for (s = 1; s <= o.nsteps; ++s) {
        mft_load ld;
        double t = (double)s / o.nsteps;
        if (h->count >= h->cap) {
            h->status = mft__fail(h->msg, MFT_ERR_CAPACITY, "history cap = %d records: step %d of opts->nsteps = %d needs more", h->cap, s, o.nsteps);
            h->failed_step = s; break;
        }
        mft__load_lerp(&o.load_start, &o.load_end, t, &ld);
        st = mft__qs_advance(M, &o, &lprev, &ld, x, xprev, nx, work, &inf, &nsub);
        if (st != MFT_OK) {
            h->status = st; h->failed_step = s;
            (void)mft__fail(h->msg, st, "step %d of %d (cut down to the floor of 2^-%d): %s", s, o.nsteps,
                            o.no_cut ? 0 : o.max_cuts, inf.msg);
            break;
        }
        if ((st = mft__store(M, &ld, x, nx, t, &inf, &h->rec[h->count], o.stability, work)) != MFT_OK) {
            h->status = st; h->failed_step = s;
            (void)mft__fail(h->msg, st, "record of step %d: %s", s, mft_result_string(st));
            break;
        }
        h->rec[h->count++].substeps = nsub;
        lprev = ld;
        if (o.progress) o.progress(o.user, s, o.nsteps);
    }
    mft__ws_end(ws, work, M->alloc_ctx);
    return (mft_result)h->status;
}

MFT__DEF mft_result mft_history_write_csv(const char *path, const mft_model *M, const mft_history *h)
{
    FILE *f;
    int i;
    if (!M || !h || !path || (h->count > 0 && !h->rec)) return MFT_ERR_ARG;
    f = mft__hist_csv_open(path, "step,t,Fz,uz_prescribed,reaction,end_uz,end_us,end_theta,E_helical,E_connector,"
                                 "E_contact,E_external,E_total,iterations,relaxed,stable", M, 0);
    if (!f) return MFT_ERR_IO; /* could not open path */
    for (i = 0; i < h->count; ++i) {
        const mft_record *r = &h->rec[i];
        fprintf(f, "%d,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%d,%d,%d", i, r->t,
                r->load.Fz, r->load.uz, r->end.reaction, r->end.uz, r->end.us, r->end.theta, r->e.helical,
                r->e.connector, r->e.contact, r->e.external, r->e.total, r->iterations, r->relaxed, r->stable);
        mft__csv_vec(f, r->x, M->nq);
        fputc('\n', f);
    }
    return mft__file_close(f);
}

/* 14 >>continuation */
MFT__DEF mft_cont_opts mft_cont_opts_default(void)
{
    mft_cont_opts o;
    memset(&o, 0, sizeof o);
    o.max_steps = 400;
    o.ds = 0.02;
    o.ds_min = 1e-6;   /* ds_max stays 0: derived (20 ds) by resolve */
    o.direction = 1;
    o.lambda_weight = 1.0;
    o.max_iter = 12;
    o.tol_res = 1e-10;
    o.tol_locate = 1e-11;
    return o;
}

static void mft__cont_fill(mft_cont_opts *o)
{
    if (o->max_steps <= 0) o->max_steps = 400;
    if (!(o->ds > 0.0)) o->ds = 0.02;
    if (!(o->ds_min > 0.0)) o->ds_min = 1e-6;
    if (!(o->ds_max > 0.0)) o->ds_max = 20.0 * o->ds;
    if (o->ds_max < o->ds) o->ds_max = o->ds;
    if (o->ds_min > o->ds) o->ds_min = o->ds;
    if (o->direction == 0) o->direction = 1;
    if (!(o->lambda_weight > 0.0)) o->lambda_weight = 1.0;
    if (o->max_iter <= 0) o->max_iter = 12;
    if (!(o->tol_res > 0.0)) o->tol_res = 1e-10;
    if (!(o->tol_locate > 0.0)) o->tol_locate = 1e-11;
}

static int mft__cont_opts_check(const mft_cont_opts *o)
{
    if (o->max_steps < 0 || o->max_iter < 0 || o->corner_after < 0 || o->ds < 0.0 || o->ds_min < 0.0 || o->ds_max < 0.0 ||
        o->lambda_weight < 0.0 || o->tol_res < 0.0 || o->tol_locate < 0.0 || o->direction < -1 || o->direction > 1)
        return MFT_ERR_ARG;
    if (!mft__finite(o->ds) || !mft__finite(o->ds_min) || !mft__finite(o->ds_max) || !mft__finite(o->lambda_min) ||
        !mft__finite(o->lambda_max) || !mft__finite(o->lambda_weight) || !mft__finite(o->tol_res) ||
        !mft__finite(o->tol_locate))
        return MFT_ERR_NONFINITE;
    return MFT_OK;
}

MFT__DEF mft_result mft_cont_opts_resolve(const mft_cont_opts *in, mft_cont_opts *out, char *msg)
{
    static const char *dn[] = {"ds", "ds_min", "ds_max", "lambda_weight", "tol_res", "tol_locate", "lambda_min",
                               "lambda_max"};
    mft_cont_opts o;
    double dv[8];
    int i;
    if (!out) return mft__fail(msg, MFT_ERR_ARG, "mft_cont_opts_resolve: out is NULL");
    o = in ? *in : mft_cont_opts_default();
    dv[0] = o.ds; dv[1] = o.ds_min; dv[2] = o.ds_max; dv[3] = o.lambda_weight;
    dv[4] = o.tol_res; dv[5] = o.tol_locate; dv[6] = o.lambda_min; dv[7] = o.lambda_max;
    for (i = 0; i < 8; ++i) {
        if (!mft__finite(dv[i])) return mft__fail(msg, MFT_ERR_NONFINITE, "opts->%s is not finite", dn[i]);
        if (i < 6 && dv[i] < 0.0) return mft__fail(msg, MFT_ERR_ARG, "opts->%s = %g must be >= 0", dn[i], dv[i]);
    }
    if (o.max_steps < 0) return mft__fail(msg, MFT_ERR_ARG, "opts->max_steps = %d must be >= 0", o.max_steps);
    if (o.max_iter < 0) return mft__fail(msg, MFT_ERR_ARG, "opts->max_iter = %d must be >= 0", o.max_iter);
    if (o.corner_after < 0) return mft__fail(msg, MFT_ERR_ARG, "opts->corner_after = %d must be >= 0", o.corner_after);
    if (o.direction < -1 || o.direction > 1)
        return mft__fail(msg, MFT_ERR_ARG, "opts->direction = %d must be -1, 0 or +1", o.direction);
    if (mft__cont_opts_check(&o) != MFT_OK) return mft__fail(msg, MFT_ERR_ARG, "opts: a field is out of range");
    mft__cont_fill(&o);
    *out = o;
    if (msg) msg[0] = 0;
    return MFT_OK;
}

/* path storage: the history core with one array (x) per point */
static void mft__path_layout(int nx, mft__hist_layout *L)
{
    memset(L, 0, sizeof *L);
    L->who = "mft_path";
    L->rec_size = sizeof(mft_path_point);
    L->narr = 1;
    L->off[0] = offsetof(mft_path_point, x);
    L->len[0] = nx > 0 ? (size_t)nx : 0;
}

MFT__DEF size_t mft_path_size(int nx, int cap)
{
    mft__hist_layout L;
    if (nx < 1 || cap < 1) return 0;
    mft__path_layout(nx, &L);
    return mft__hist_bytes(&L, cap);
}

MFT__DEF mft_result mft_path_init(mft_path *p, int nx, int cap, void *buf, size_t bytes)
{
    mft__hist_layout L;
    void *pts = NULL;
    mft_result st;
    if (!p || nx < 1 || cap < 1 || !buf) return MFT_ERR_ARG;
    memset(p, 0, sizeof *p);
    mft__path_layout(nx, &L);
    if ((st = mft__hist_carve(&L, cap, buf, bytes, NULL, &pts)) != MFT_OK) return st;
    p->cap = cap; p->nx = nx;
    p->pt = (mft_path_point *)pts;
    return MFT_OK;
}

MFT__DEF mft_result mft_path_alloc(mft_path *p, int nx, int cap, void *alloc_ctx)
{
    void *mem;
    if (!p || nx < 1 || cap < 1) return MFT_ERR_ARG;
    memset(p, 0, sizeof *p);
    mem = MFT_MALLOC(mft_path_size(nx, cap), alloc_ctx);
    if (!mem) return MFT_ERR_NOMEM;
    return mft__hist_own(mft_path_init(p, nx, cap, mem, mft_path_size(nx, cap)), alloc_ctx, mem, &p->owned,
                         &p->alloc_ctx);
}

MFT__DEF void mft_path_free(mft_path *p)
{
    if (p && p->owned) MFT_FREE(p->owned, p->alloc_ctx);
    if (p) memset(p, 0, sizeof *p);
}

/* Workspace of one continuation run. y = (x, lambda) has n1 = nx + 1
 * entries. The only factorization is mft__cont_lsolve's. */
typedef struct mft__cw {
    const mft_cont_problem *pb;
    mft_cont_opts o;
    int nx, n1, nq, nsolves;
    double cstep;         /* parameter length of the last corner step */
    const double *jat;    /* the point w->J and w->rl were last evaluated at by a
                             converged corrector (NULL: unknown)                */
    double *J, *B, *r, *rl, *rp, *dy, *c, *ya, *ta, *yb, *tb, *yp, *tp, *ys;
    double *sd, *sc, *ov; /* step predictor direction, its constraint (sc.sd = 1), orientation */
    int *piv, *lists;     /* pivots and non-zero lists of the factors in B         */
    int *perm, *pinv, *deg; /* B = P [J rl; c^T] P^T: perm[k] the entry of y in
                             place k (a band ordering of J's pattern), pinv its
                             inverse; perm[0] < 0 until mft__cont_order ran     */
    double *pv;           /* permuted right-hand side                              */
    double bmax;          /* largest |entry| of B (mft__cont_border)               */
    unsigned long long *jm, *bm; /* n1 <= 64: the non-zeros of each row of w->J (jm_ok 1;
                             -1: J is current, its patterns not made yet, 0: not
                             current) and of B as mft__cont_border filled it (bm_ok) */
    int jm_ok, bm_ok;
    int bz;               /* 1: B holds the factors of a completed bit-mask LU, whose
                             non-zeros are its diagonal and its lists (w->lists) */
    const double *lu_at, *lu_c; /* the corrector converged at lu_at with the factors of
                             its last iteration (constraint row lu_c) still in B:
                             the tangent there is one solve with them (NULL: none) */
} mft__cw;

/* The one factorization of the driver (dense LU on the bordered system),
 * and the solve; the factors stay in A (mft__cont_tangent solves with them
 * again). */
/* The solve with the factors in w->B: b (n1, the order of y) in place. */
static void mft__cont_apply(mft__cw *w, double *b)
{
    int i;
    for (i = 0; i < w->n1; ++i) w->pv[i] = b[w->perm[i]];
    mft__lu_apply(w->n1, w->B, w->piv, w->pv, w->lists);
    for (i = 0; i < w->n1; ++i) b[w->perm[i]] = w->pv[i];
}

/* Factor w->B (filled by mft__cont_border, its largest |entry| bmax) and
 * solve for b in place. */
static int mft__cont_lsolve(mft__cw *w, double *b)
{
    ++w->nsolves;
    w->lu_at = NULL;
    if (w->bm_ok) {
        if (mft__lu_factor_bits(w->n1, w->B, w->piv, w->bmax, w->lists, w->bm) != MFT_OK) return MFT_ERR_SINGULAR;
        w->bz = 1;
    } else if (mft__lu_factor_amax(w->n1, w->B, w->piv, w->bmax, w->lists) != MFT_OK) return MFT_ERR_SINGULAR;
    mft__cont_apply(w, b);
    return MFT_OK;
}

/* The order of the bordered system's unknowns (once per run, from the
 * pattern of the first J): reverse Cuthill-McKee on the graph of J + J^T,
 * the border (lambda) last. The chain of modules couples neighbours only,
 * so the factors stay in a band and the LU (mft__lu_factor_amax passes over
 * non-zeros only) does a fraction of the dense work. The numbers are those
 * of the unpermuted system up to rounding (pivoting is partial either way). */
static void mft__cont_order(mft__cw *w)
{
    int nx = w->nx, i, k, head = 0, tail = 0, *q = w->perm, *seen = w->pinv;
    for (i = 0; i < nx; ++i) {
        w->deg[i] = 0; seen[i] = 0;
        for (k = 0; k < nx; ++k) if (k != i && (w->J[i * nx + k] != 0.0 || w->J[k * nx + i] != 0.0)) ++w->deg[i];
    }
    while (tail < nx) {
        int start = -1;
        for (i = 0; i < nx; ++i) if (!seen[i] && (start < 0 || w->deg[i] < w->deg[start])) start = i;
        q[tail++] = start; seen[start] = 1;
        while (head < tail) {
            int v = q[head++], first = tail, a, b;
            for (k = 0; k < nx; ++k)
                if (!seen[k] && (w->J[v * nx + k] != 0.0 || w->J[k * nx + v] != 0.0)) { q[tail++] = k; seen[k] = 1; }
            for (a = first + 1; a < tail; ++a) /* neighbours by degree */
                for (b = a; b > first && w->deg[q[b]] < w->deg[q[b - 1]]; --b) { int t = q[b]; q[b] = q[b - 1]; q[b - 1] = t; }
        }
    }
    for (i = 0; i < nx / 2; ++i) { int t = q[i]; q[i] = q[nx - 1 - i]; q[nx - 1 - i] = t; }
    q[nx] = nx;
    for (i = 0; i <= nx; ++i) w->pinv[q[i]] = i;
}

static int mft__cont_eval(mft__cw *w, const double *y, double *r, double *J, double *rl)
{
    const mft_cont_problem *pb = w->pb;
    double lam = y[w->nx], h = pb->h_lambda > 0.0 ? pb->h_lambda : 1e-6 * (1.0 + fabs(lam));
    int st, i;
    if (J) { w->jat = NULL; w->jm_ok = 0; }
    st = pb->residual(pb->user, lam, y, r, J);
    if (J == w->J && st == MFT_OK && w->n1 <= 64) w->jm_ok = -1; /* the row patterns when asked for */
    if (st != MFT_OK || !rl) return st;
    if (pb->dlambda) return pb->dlambda(pb->user, lam, y, r, rl);
    st = pb->residual(pb->user, lam + h, y, rl, NULL);
    if (st != MFT_OK) return st;
    st = pb->residual(pb->user, lam - h, y, w->rp, NULL);
    if (st != MFT_OK) return st;
    for (i = 0; i < w->nx; ++i) rl[i] = (rl[i] - w->rp[i]) / (2.0 * h);
    return MFT_OK;
}

/* weighted inner product of two n1-vectors (q block and lambda) */
static double mft__cont_dot(const mft__cw *w, const double *a, const double *b)
{
    double s = 0.0, wl = w->o.lambda_weight;
    int i;
    for (i = 0; i < w->nq; ++i) s += a[i] * b[i];
    return s + wl * wl * a[w->nx] * b[w->nx];
}

/* Are the row patterns of w->J at hand (n1 <= 64; made on first use)? */
static int mft__cont_jm(mft__cw *w)
{
    int i;
    if (w->jm_ok < 0) {
        for (i = 0; i < w->nx; ++i) w->jm[i] = mft__nz_mask(w->J + (size_t)i * w->nx, w->nx);
        w->jm_ok = 1;
    }
    return w->jm_ok;
}

/* B to zero: where the factors of the last LU are not zero (its diagonal
 * and lists; any other entry is a zero the next LU reads only where J or
 * the fill puts a value), else all of it. */
static void mft__cont_clear(mft__cw *w)
{
    int k, t, n1 = w->n1;
    if (!w->bz) { memset(w->B, 0, sizeof(double) * (size_t)n1 * (size_t)n1); return; }
    for (k = 0; k < n1; ++k) {
        const int *ju = w->lists + w->lists[k] + 1, *il = ju + ju[-1] + 1;
        double *rk = w->B + (size_t)k * n1;
        rk[k] = 0.0;
        for (t = 0; t < ju[-1]; ++t) rk[ju[t]] = 0.0;
        for (t = 0; t < il[-1]; ++t) w->B[(size_t)il[t] * n1 + k] = 0.0;
    }
    w->bz = 0;
}

/* Bordered matrix [J rl; c^T] into w->B from w->J, w->rl and c (n1). */
static void mft__cont_border(mft__cw *w, const double *c)
{
    int i, k, nx = w->nx, n1 = w->n1;
    const int *pi = w->pinv;
    double amax = 0.0;
    if (w->perm[0] < 0) mft__cont_order(w);
    if (mft__cont_jm(w)) { /* the non-zeros only, and B's pattern for the LU */
        mft__cont_clear(w);
        for (i = 0; i < n1; ++i) w->bm[i] = 0ULL;
        for (i = 0; i < nx; ++i) {
            double *row = w->B + (size_t)pi[i] * n1;
            const double *ji = w->J + (size_t)i * nx;
            unsigned long long m, b = 0ULL;
            for (m = w->jm[i]; m; m &= m - 1) {
                k = mft__ctz64(m);
                row[pi[k]] = ji[k]; b |= MFT__BIT(pi[k]);
                if (fabs(ji[k]) > amax) amax = fabs(ji[k]);
            }
            if (w->rl[i] != 0.0) { row[pi[nx]] = w->rl[i]; b |= MFT__BIT(pi[nx]); }
            if (fabs(w->rl[i]) > amax) amax = fabs(w->rl[i]);
            w->bm[pi[i]] = b;
        }
        for (k = 0; k < n1; ++k) {
            w->B[(size_t)pi[nx] * n1 + pi[k]] = c[k];
            if (c[k] != 0.0) w->bm[pi[nx]] |= MFT__BIT(pi[k]);
            if (fabs(c[k]) > amax) amax = fabs(c[k]);
        }
        w->bmax = amax;
        w->bm_ok = 1;
        return;
    }
    w->bm_ok = 0; /* the LU finds the pattern itself */
    w->bz = 0;
    for (i = 0; i < nx; ++i) {
        double *row = w->B + (size_t)pi[i] * n1;
        const double *ji = w->J + (size_t)i * nx;
        for (k = 0; k < nx; ++k) { row[pi[k]] = ji[k]; if (fabs(ji[k]) > amax) amax = fabs(ji[k]); }
        row[pi[nx]] = w->rl[i];
        if (fabs(w->rl[i]) > amax) amax = fabs(w->rl[i]);
    }
    for (k = 0; k < n1; ++k) { w->B[(size_t)pi[nx] * n1 + pi[k]] = c[k]; if (fabs(c[k]) > amax) amax = fabs(c[k]); }
    w->bmax = amax;
}

/* Corrector: Newton on R(y) = 0, c.(y - yref) = sigma, from y (in/out).
 * c is the weighted direction (n1). Returns MFT_OK or a negative code. */
static int mft__cont_correct(mft__cw *w, const double *yref, const double *c, double sigma, double *y, int *iters)
{
    int it, i, st, fac = 0;
    double rn = HUGE_VAL, g;
    w->lu_at = NULL;
    for (it = 0; it <= w->o.max_iter; ++it) {
        if (iters) *iters = it; /* the count so far, on every return */
        st = mft__cont_eval(w, y, w->r, w->J, w->rl);
        if (st != MFT_OK) return st;
        rn = mft__maxabs(w->r, w->nx);
        g = -sigma;
        for (i = 0; i < w->n1; ++i) g += c[i] * (y[i] - yref[i]);
        if (!mft__finite(rn) || rn > 1e8) return MFT_ERR_NOT_CONVERGED;
        if (it >= 6 && rn > 1e-4) return MFT_ERR_NOT_CONVERGED; /* cycling between law pieces */
        if (rn < w->o.tol_res && fabs(g) < 1e-12 * (1.0 + fabs(sigma))) {
            if (iters) *iters = it;
            w->jat = y; /* J, rl at the converged y: the tangent reuses them */
            if (fac) { w->lu_at = y; w->lu_c = c; } /* or the last factors */
            return MFT_OK;
        }
        if (it == w->o.max_iter) break;
        mft__cont_border(w, c);
        for (i = 0; i < w->nx; ++i) w->dy[i] = -w->r[i];
        w->dy[w->nx] = -g;
        if (mft__cont_lsolve(w, w->dy) != MFT_OK) return MFT_ERR_SINGULAR;
        fac = 1;
        for (i = 0; i < w->n1; ++i) y[i] += w->dy[i];
    }
    if (iters) *iters = it;
    return MFT_ERR_NOT_CONVERGED;
}

/* The solve [J rl; c^T] t = e_n1 at the converged point with the factors of
 * the corrector's last iteration (one corrector step away), refined against
 * the bordered matrix at the point (w->J, w->rl, c) until every row's
 * residual is below 1e-13 of the row's |terms| (at most 3 times; MFT_ERR_
 * NOT_CONVERGED if not: across a corner of a law the factors do not fit). */
static int mft__cont_refine(mft__cw *w, const double *c, double *t)
{
    int i, k, pass, nx = w->nx, n1 = w->n1;
    double *r = w->dy;
    mft__cont_apply(w, t);
    for (pass = 0; pass < 4; ++pass) {
        int bad = 0;
        for (i = 0; i <= nx; ++i) {
            const double *a = i < nx ? w->J + (size_t)i * nx : c;
            double s = i < nx ? w->rl[i] * t[nx] : c[nx] * t[nx], m = fabs(s);
            if (i < nx && mft__cont_jm(w)) { /* the same terms, over the row's non-zeros */
                unsigned long long b;
                for (b = w->jm[i]; b; b &= b - 1) { k = mft__ctz64(b); s += a[k] * t[k]; m += fabs(a[k] * t[k]); }
            } else
                for (k = 0; k < nx; ++k) if (a[k] != 0.0) { s += a[k] * t[k]; m += fabs(a[k] * t[k]); }
            r[i] = (i == nx ? 1.0 : 0.0) - s;
            if (fabs(r[i]) > 1e-13 * m) bad = 1;
        }
        if (!bad) return MFT_OK;
        if (pass == 3) break;
        mft__cont_apply(w, r);
        for (i = 0; i < n1; ++i) t[i] += r[i];
    }
    return MFT_ERR_NOT_CONVERGED;
}

/* Unit tangent at y: [J rl; c^T] t = e_n1, normalised, so that c.t > 0.
 * c is the constraint row of the current step (w->sc): W ta for an arclength
 * step (the orientation of the previous tangent), e_k / ta_k for a local
 * step in coordinate k (y_k keeps moving the way it did), which keeps the
 * orientation through folds and through corners of the laws. */
static int mft__cont_tangent(mft__cw *w, const double *y, const double *c, double *t)
{
    int i, st;
    double nrm;
    for (i = 0; i < w->n1; ++i) t[i] = 0.0;
    t[w->nx] = 1.0;
    if (!(w->lu_at == y && w->lu_c == c && w->jat == y && mft__cont_refine(w, c, t) == MFT_OK)) {
        for (i = 0; i < w->n1; ++i) t[i] = 0.0;
        t[w->nx] = 1.0;
        if (w->jat != y) {
            st = mft__cont_eval(w, y, w->r, w->J, w->rl);
            if (st != MFT_OK) return st;
        }
        mft__cont_border(w, c);
        if (mft__cont_lsolve(w, t) != MFT_OK) return MFT_ERR_SINGULAR;
    }
    w->jat = NULL;
    nrm = sqrt(mft__cont_dot(w, t, t));
    if (!(nrm > 0.0) || !mft__finite(nrm)) return MFT_ERR_SINGULAR;
    for (i = 0; i < w->n1; ++i) t[i] /= nrm;
    return MFT_OK;
}

/* Tangent at y of the current step. */
static int mft__cont_tangent_from(mft__cw *w, const double *ya, const double *y, double *t)
{
    (void)ya;
    return mft__cont_tangent(w, y, w->sc, t);
}

/* Negative eigenvalues of a reduced Hessian (below -1e-9 of the largest in
 * magnitude). */
static int mft__cont_nneg(const mft_stability_info *si)
{
    int i, n = 0, nz = si->ndof < 4 * MFT_MAX_MODULES ? si->ndof : 4 * MFT_MAX_MODULES;
    double emax;
    if (nz <= 0) return 0;
    emax = fabs(si->eig[0]) > fabs(si->eig[nz - 1]) ? fabs(si->eig[0]) : fabs(si->eig[nz - 1]);
    if (!(emax > 0.0)) emax = 1.0;
    for (i = 0; i < nz; ++i) if (si->eig[i] < -1e-9 * emax) ++n;
    return n;
}

/* Reduced Hessian of a callback problem from J: q block, rows nq.. as
 * equality constraints, unscaled (mft_stability's core). */
static int mft__cont_generic_stab(mft__cw *w, const double *y, int *stable, int *nneg, int *ndof, double *min_eig,
                                  double *dir)
{
    int nx = w->nx, nq = w->nq, i, st, rows[MFT_STATE_MAX_X + 1];
    mft_stability_info si;
    void *mem;
    if (nx - nq > MFT_STATE_MAX_X + 1) return MFT_ERR_ARG;
    st = mft__cont_eval(w, y, w->r, w->J, NULL);
    if (st != MFT_OK) return st;
    mem = MFT_MALLOC(sizeof(double) * (4 * (size_t)nx * (size_t)nx + 2 * (size_t)nx), w->pb->alloc_ctx);
    if (!mem) return MFT_ERR_NOMEM;
    for (i = nq; i < nx; ++i) rows[i - nq] = i;
    memset(&si, 0, sizeof si);
    st = mft__reduced_hessian(nx, nq, w->J, rows, nx - nq, NULL, 0, &si, dir, (double *)mem);
    MFT_FREE(mem, w->pb->alloc_ctx);
    *stable = si.stable; *ndof = si.ndof; *min_eig = si.min_eig; *nneg = mft__cont_nneg(&si);
    return st;
}

typedef struct mft__cpt { int stable, nneg, ndof, nactive; double min_eig; unsigned long long active; } mft__cpt;
#define MFT__CONT_MAXEV 10

static int mft__cont_classify(mft__cw *w, const double *y, mft__cpt *c, double *dir)
{
    const mft_cont_problem *pb = w->pb;
    memset(c, 0, sizeof *c);
    if (w->o.no_stability) { c->stable = -1; c->nneg = -1; }
    if (w->o.no_stability && w->o.no_contact) { c->nactive = -1; return MFT_OK; } /* nothing to evaluate */
    if (pb->stability) {
        int st = pb->stability(pb->user, y[w->nx], y, &c->stable, &c->nneg, &c->ndof, &c->min_eig, &c->active, dir);
        if (w->o.no_stability) { c->stable = -1; c->nneg = -1; }
        return st;
    }
    if (w->o.no_stability) return MFT_OK;
    return mft__cont_generic_stab(w, y, &c->stable, &c->nneg, &c->ndof, &c->min_eig, dir);
}

static int mft__cont_popcount(unsigned long long v) { int n = 0; while (v) { n += (int)(v & 1ULL); v >>= 1; } return n; }

static int mft__cont_store(mft__cw *w, mft_path *p, const double *y, const double *t, double s, int kind,
                           const mft__cpt *c, int iters)
{
    mft_path_point *pt;
    if (p->count >= p->cap) return MFT_ERR_CAPACITY;
    pt = &p->pt[p->count++];
    memcpy(pt->x, y, sizeof(double) * (size_t)w->nx);
    pt->lambda = y[w->nx];
    pt->s = s;
    pt->tl = t ? t[w->nx] : 0.0;
    pt->kind = kind;
    pt->stable = c->stable; pt->nneg = c->nneg; pt->ndof = c->ndof; pt->min_eig = c->min_eig;
    pt->nactive = c->nactive < 0 ? -1 : mft__cont_popcount(c->active);
    pt->iterations = iters;
    pt->reaction = 0.0; pt->end_uz = 0.0; pt->label[0] = 0;
    if (w->pb->annotate) w->pb->annotate(w->pb->user, pt->lambda, pt->x, pt);
    if (kind == MFT_PT_FOLD) ++p->nfold;
    if (kind == MFT_PT_BRANCH) ++p->nbranch;
    if (kind == MFT_PT_CONTACT) ++p->ncontact;
    return MFT_OK;
}

/* Step parametrisations: pseudo-arclength (predictor along ta, constraint
 * W ta . (y - ya) = sigma) or a local one in coordinate i (y_i - ya_i =
 * sigma ta_i, used where a corner of a piecewise-linear law turns the path
 * by more than 90 degrees and no arclength hyperplane meets it ahead). */
static void mft__cont_set_arc(mft__cw *w, const double *ta)
{
    int i;
    for (i = 0; i < w->n1; ++i) { w->sd[i] = ta[i]; w->sc[i] = 0.0; }
    for (i = 0; i < w->nq; ++i) w->sc[i] = ta[i];
    w->sc[w->nx] = w->o.lambda_weight * w->o.lambda_weight * ta[w->nx];
}
static void mft__cont_set_local(mft__cw *w, const double *ta, int k)
{
    int i;
    for (i = 0; i < w->n1; ++i) { w->sd[i] = ta[i]; w->sc[i] = 0.0; }
    w->sc[k] = 1.0 / ta[k];
}

/* Point at parameter sigma of the current step from ya into y. */
static int mft__cont_probe(mft__cw *w, const double *ya, double sigma, double *y, int *iters)
{
    int i;
    for (i = 0; i < w->n1; ++i) y[i] = ya[i] + sigma * w->sd[i];
    return mft__cont_correct(w, ya, w->sc, sigma, y, iters);
}

/* Point at parameter sigma of the current step, predicted from the
 * converged point y0 at parameter s0 of the same step. */
static int mft__cont_probe_from(mft__cw *w, const double *ya, const double *y0, double s0, double sigma, double *y)
{
    int i;
    for (i = 0; i < w->n1; ++i) y[i] = y0[i] + (sigma - s0) * w->sd[i];
    return mft__cont_correct(w, ya, w->sc, sigma, y, NULL);
}

/* Locate an event of `kind` inside (0, ds] of the step from ya (whose
 * converged end is yb) by bisection on an indicator: fold -> sign of
 * t_lambda (sa at ya), branch -> nneg, contact -> the active mask. Each
 * probe is predicted from the nearer bracket end. The point returned lies
 * just past the event. */
static int mft__cont_locate(mft__cw *w, int kind, const double *ya, double a, const double *y0, double sa,
                            const mft__cpt *ca, double ds, const double *yb, double *sig_out, double *y_out,
                            double *t_out, mft__cpt *c_out)
{
    double b = ds, *ylo = w->yp;
    int it = 0, st;
    mft__cpt cb;
    memcpy(ylo, y0, sizeof(double) * (size_t)w->n1);
    memcpy(y_out, yb, sizeof(double) * (size_t)w->n1);
    while (b - a > w->o.tol_locate && it < 100) {
        double m = 0.5 * (a + b);
        int same;
        ++it;
        st = mft__cont_probe_from(w, ya, ylo, a, m, w->ys);
        if (st != MFT_OK) st = mft__cont_probe_from(w, ya, y_out, b, m, w->ys);
        if (st != MFT_OK) { /* Newton cycling between the pieces of a kink: more iterations */
            int mi = w->o.max_iter;
            w->o.max_iter = 5 * mi;
            st = mft__cont_probe_from(w, ya, ylo, a, m, w->ys);
            w->o.max_iter = mi;
        }
        if (st != MFT_OK) return st;
        if (kind == MFT_PT_FOLD) {
            st = mft__cont_tangent_from(w, ya, w->ys, w->tp);
            if (st != MFT_OK) return st;
            same = (w->tp[w->nx] > 0.0) == (sa > 0.0);
        } else {
            st = mft__cont_classify(w, w->ys, &cb, NULL);
            if (st != MFT_OK) return st;
            same = kind == MFT_PT_BRANCH ? cb.nneg == ca->nneg : cb.active == ca->active;
        }
        if (same) { a = m; memcpy(ylo, w->ys, sizeof(double) * (size_t)w->n1); }
        else { b = m; memcpy(y_out, w->ys, sizeof(double) * (size_t)w->n1); }
    }
    st = mft__cont_tangent_from(w, ya, y_out, t_out);
    if (st == MFT_OK) st = mft__cont_classify(w, y_out, c_out, NULL);
    *sig_out = b;
    return st;
}

/* Corner step: the local parametrisation in each of the (up to 8) entries
 * of y with the largest tangent components; the first that converges
 * within dmax of ya is the step (parameter h along the tangent). */
static int mft__cont_corner(mft__cw *w, double h, double dmax, double *ds, int *iters)
{
    int used[MFT_STATE_MAX_X + 2], tries, i, st = MFT_ERR_NOT_CONVERGED;
    for (i = 0; i < w->n1 && i < MFT_STATE_MAX_X + 2; ++i) used[i] = 0;
    for (tries = 0; tries < 8; ++tries) {
        int k = -1;
        double best = 0.0, wl = w->o.lambda_weight;
        for (i = 0; i < w->n1 && i < MFT_STATE_MAX_X + 2; ++i) {
            double v = i == w->nx ? wl * fabs(w->ta[i]) : (i < w->nq ? fabs(w->ta[i]) : 0.0);
            if (!used[i] && v > best) { best = v; k = i; }
        }
        if (k < 0 || best < 1e-3) break;
        used[k] = 1;
        mft__cont_set_local(w, w->ta, k);
        st = mft__cont_probe(w, w->ya, h, w->yb, iters);
        if (st == MFT_OK) st = mft__cont_tangent_from(w, w->ya, w->yb, w->tb);
        if (st == MFT_OK) {
            double d;
            for (i = 0; i < w->n1; ++i) w->ov[i] = w->yb[i] - w->ya[i];
            d = sqrt(mft__cont_dot(w, w->ov, w->ov));
            if (d > dmax) { st = MFT_ERR_NOT_CONVERGED; continue; } /* landed elsewhere */
            /* the step as a parameter of this parametrisation; ds is the length taken */
            *ds = d > w->o.ds_min ? d : w->o.ds_min;
            w->cstep = h;
            return MFT_OK;
        }
    }
    return st;
}

/* The workspace of a run (opts filled): the arrays of w, the event slots
 * and the start after w->ys (mft__cont_run carves those). Returns the
 * memory to free (MFT_FREE with pb->alloc_ctx), NULL when out of memory. */
static void *mft__cw_open(mft__cw *w, const mft_cont_problem *pb, const mft_cont_opts *opts)
{
    size_t n1 = (size_t)pb->nx + 1, nx = (size_t)pb->nx, bytes;
    void *mem;
    double *tail;
    memset(w, 0, sizeof *w);
    w->pb = pb;
    w->o = *opts;
    mft__cont_fill(&w->o);
    w->nx = pb->nx; w->n1 = pb->nx + 1; w->nq = pb->nq;
    bytes = sizeof(double) * (nx * nx + n1 * n1 + (19 + 2 * MFT__CONT_MAXEV) * n1) + sizeof(unsigned long long) * 2 * n1 +
            sizeof(int) * (n1 * n1 + 6 * n1) + 64;
    mem = MFT_MALLOC(bytes, pb->alloc_ctx);
    if (!mem) return NULL;
    w->J = (double *)mem; w->B = w->J + nx * nx;
    w->r = w->B + n1 * n1; w->rl = w->r + n1; w->rp = w->rl + n1; w->dy = w->rp + n1; w->c = w->dy + n1;
    w->ya = w->c + n1; w->ta = w->ya + n1; w->yb = w->ta + n1; w->tb = w->yb + n1; w->yp = w->tb + n1; w->tp = w->yp + n1;
    w->ys = w->tp + n1;
    tail = w->ys + n1 * (size_t)(1 + 2 * MFT__CONT_MAXEV) + 2 * n1; /* event slots, start point and tangent */
    w->sd = tail; w->sc = w->sd + n1; w->ov = w->sc + n1;
    w->pv = w->ov + n1;
    w->jm = (unsigned long long *)(void *)(w->pv + n1); w->bm = w->jm + n1;
    w->piv = (int *)(void *)(w->bm + n1);
    w->lists = w->piv + n1;
    w->perm = w->lists + n1 * n1 + 2 * n1; w->pinv = w->perm + n1; w->deg = w->pinv + n1;
    w->perm[0] = -1;
    return mem;
}

/* The corrector at fixed lambda (y = (x, lambda), in place): the start of
 * a path, and mft_cont_solve. */
static int mft__cont_fixed(mft__cw *w, double *y, int *iters)
{
    int i;
    memcpy(w->yb, y, sizeof(double) * (size_t)w->n1);
    for (i = 0; i < w->n1; ++i) w->c[i] = 0.0;
    w->c[w->nx] = 1.0;
    return mft__cont_correct(w, w->yb, w->c, 0.0, y, iters);
}

static int mft__cont_run(const mft_cont_problem *pb, const double *y0, const double *t0, const mft_cont_opts *opts,
                         mft_path *p)
{
    mft__cw w;
    void *mem;
    size_t n1;
    int st, i, step, iters = 0, bounded, nev, e, ncut;
    double ds, s = 0.0, lo, hi, sig, len;
    mft__cpt ca, cb, cev[MFT__CONT_MAXEV];
    double sev[MFT__CONT_MAXEV];
    int kev[MFT__CONT_MAXEV];
    double *yev[MFT__CONT_MAXEV], *tev[MFT__CONT_MAXEV], *ystart, *tstart;
    p->count = 0; p->status = MFT_OK; p->stop = MFT_STOP_NONE; p->nfold = p->nbranch = p->ncontact = 0;
    p->nsolves = 0;
    mem = mft__cw_open(&w, pb, opts);
    if (!mem) { p->status = MFT_ERR_NOMEM; p->stop = MFT_STOP_FAILED; return MFT_ERR_NOMEM; }
    n1 = (size_t)w.n1;
    for (e = 0; e < MFT__CONT_MAXEV; ++e) { yev[e] = w.ys + n1 * (size_t)(1 + 2 * e); tev[e] = yev[e] + n1; }
    ystart = tev[MFT__CONT_MAXEV - 1] + n1; tstart = ystart + n1;
    bounded = w.o.lambda_min < w.o.lambda_max;
    lo = w.o.lambda_min; hi = w.o.lambda_max;
    ds = w.o.ds;
    memcpy(w.ya, y0, sizeof(double) * n1);
    if (t0) {
        memcpy(w.ta, t0, sizeof(double) * n1);
        st = mft__cont_eval(&w, w.ya, w.r, NULL, NULL);
        if (st == MFT_OK && !(mft__maxabs(w.r, w.nx) < 1e3 * w.o.tol_res)) st = MFT_ERR_NOT_CONVERGED;
    } else {
        /* the start, corrected at fixed lambda0 */
        st = mft__cont_fixed(&w, w.ya, &iters);
        for (i = 0; i < w.n1; ++i) w.ov[i] = 0.0;
        w.ov[w.nx] = (double)w.o.direction;
        if (st == MFT_OK) st = mft__cont_tangent(&w, w.ya, w.ov, w.ta);
    }
    if (st == MFT_OK) st = mft__cont_classify(&w, w.ya, &ca, NULL);
    if (st == MFT_OK) st = mft__cont_store(&w, p, w.ya, w.ta, 0.0, MFT_PT_START, &ca, iters);
    if (st != MFT_OK) { p->status = st; p->stop = MFT_STOP_FAILED; p->nsolves = w.nsolves; MFT_FREE(mem, pb->alloc_ctx); return st; }
    memcpy(ystart, w.ya, sizeof(double) * n1);
    memcpy(tstart, w.ta, sizeof(double) * n1);
    for (step = 0; step < w.o.max_steps; ++step) {
        /* predictor-corrector, cutting the step on failure or a sharp turn */
        w.cstep = 0.0;
        ncut = 0;
        for (;;) {
            mft__cont_set_arc(&w, w.ta);
            st = mft__cont_probe(&w, w.ya, ds, w.yb, &iters);
            if (st == MFT_OK) st = mft__cont_tangent_from(&w, w.ya, w.yb, w.tb);
            if (st == MFT_OK && mft__cont_dot(&w, w.ta, w.tb) < 0.9 && ds > 4.0 * w.o.ds_min) st = MFT_ERR_NOT_CONVERGED;
            if (st == MFT_OK) break;
#ifdef MFT_CONT_DEBUG
            fprintf(stderr, "cont: step %d ds %.3g st %d lam %.9g\n", step, ds, st, w.ya[w.nx]);
#endif
            ds *= 0.5;
            if ((++ncut == w.o.corner_after && ncut > 0) || ds < w.o.ds_min) {
                /* a corner: step in the coordinates that move most, one at a
                 * time (at the floor, and after corner_after cuts if set) */
                double ds_keep = ds;
                if (ds < w.o.ds_min) st = mft__cont_corner(&w, w.o.ds, HUGE_VAL, &ds, &iters);
                else st = mft__cont_corner(&w, ds, 3.0 * ds, &ds, &iters);
                if (st == MFT_OK || ds_keep < w.o.ds_min) break;
                ds = ds_keep;
            }
        }
        if (st != MFT_OK) { p->status = st; p->stop = MFT_STOP_FAILED; break; }
        /* sig: extent of the step in its own parameter; len: its arclength */
        sig = w.cstep > 0.0 ? w.cstep : ds;
        len = ds;
        st = mft__cont_classify(&w, w.yb, &cb, NULL);
        if (st != MFT_OK) { p->status = st; p->stop = MFT_STOP_FAILED; break; }
        /* events of this step, located in arclength */
        nev = 0;
        if ((w.ta[w.nx] > 0.0) != (w.tb[w.nx] > 0.0)) kev[nev++] = MFT_PT_FOLD;
        else if (cb.nneg >= 0 && ca.nneg >= 0 && cb.nneg != ca.nneg) kev[nev++] = MFT_PT_BRANCH;
        if (cb.active != ca.active && !w.o.no_contact) kev[nev++] = MFT_PT_CONTACT;
        for (e = 0; e < nev; ++e) {
            if (w.o.no_locate) { sev[e] = sig; memcpy(yev[e], w.yb, sizeof(double) * n1); memcpy(tev[e], w.tb, sizeof(double) * n1); cev[e] = cb; continue; }
            st = mft__cont_locate(&w, kev[e], w.ya, 0.0, w.ya, w.ta[w.nx], &ca, sig, w.yb, &sev[e], yev[e], tev[e], &cev[e]);
            /* several eigenvalues crossing in one step: one branch point each */
            while (st == MFT_OK && kev[e] == MFT_PT_BRANCH && cev[e].nneg != cb.nneg && nev < MFT__CONT_MAXEV &&
                   sev[e] < sig * (1.0 - 1e-12)) {
                kev[nev] = MFT_PT_BRANCH;
                st = mft__cont_locate(&w, MFT_PT_BRANCH, w.ya, sev[e], yev[e], 0.0, &cev[e], sig, w.yb, &sev[nev],
                                      yev[nev], tev[nev], &cev[nev]);
                if (st != MFT_OK) { st = MFT_OK; break; } /* the ones located stand */
                e = nev++;
            }
            if (st != MFT_OK) { /* not located: the step still stands */
#ifdef MFT_CONT_DEBUG
                fprintf(stderr, "cont: locate kind %d failed %d at lam %.9g\n", kev[e], st, w.ya[w.nx]);
#endif
                kev[e] = -1; st = MFT_OK;
            }
        }
        /* the bound: an end point exactly on it */
        if (bounded && (w.yb[w.nx] > hi || w.yb[w.nx] < lo)) {
            double bnd = w.yb[w.nx] > hi ? hi : lo, la = w.ya[w.nx], fr = (bnd - la) / (w.yb[w.nx] - la);
            int it3 = 0;
            for (i = 0; i < w.n1; ++i) { w.yp[i] = w.ya[i] + fr * (w.yb[i] - w.ya[i]); w.c[i] = 0.0; }
            w.c[w.nx] = 1.0;
            st = mft__cont_correct(&w, w.ya, w.c, bnd - la, w.yp, &it3);
            for (e = 0; e < nev; ++e)
                if (kev[e] >= 0 && yev[e][w.nx] >= lo && yev[e][w.nx] <= hi && sev[e] < fr * sig)
                    if (mft__cont_store(&w, p, yev[e], tev[e], s + sev[e] / sig * len, kev[e], &cev[e], 0) != MFT_OK) break;
            if (st == MFT_OK) st = mft__cont_tangent_from(&w, w.ya, w.yp, w.tp);
            if (st == MFT_OK) st = mft__cont_classify(&w, w.yp, &cb, NULL);
            if (st == MFT_OK) st = mft__cont_store(&w, p, w.yp, w.tp, s + fr * len, MFT_PT_END, &cb, it3);
            p->status = st;
            p->stop = st == MFT_OK ? MFT_STOP_BOUND : (st == MFT_ERR_CAPACITY ? MFT_STOP_CAPACITY : MFT_STOP_FAILED);
            break;
        }
        /* store the located events in arclength order, then the step */
        for (;;) {
            int best = -1;
            for (e = 0; e < nev; ++e) if (kev[e] >= 0 && (best < 0 || sev[e] < sev[best])) best = e;
            if (best < 0) break;
            st = mft__cont_store(&w, p, yev[best], tev[best], s + sev[best] / sig * len, kev[best], &cev[best], 0);
            kev[best] = -1;
            if (st != MFT_OK) break;
        }
        if (st == MFT_OK) st = mft__cont_store(&w, p, w.yb, w.tb, s + len, MFT_PT_REGULAR, &cb, iters);
        if (st != MFT_OK) { p->status = st; p->stop = st == MFT_ERR_CAPACITY ? MFT_STOP_CAPACITY : MFT_STOP_FAILED; break; }
        s += len;
        if (w.o.stop && w.o.stop(w.o.stop_user, w.yb[w.nx], w.yb)) { p->stop = MFT_STOP_USER; break; }
        if (w.o.stop_closed && step > 2) {
            double d2 = 0.0;
            for (i = 0; i < w.n1; ++i) w.yp[i] = w.yb[i] - ystart[i];
            d2 = sqrt(mft__cont_dot(&w, w.yp, w.yp));
            if (d2 < 0.5 * ds && mft__cont_dot(&w, tstart, w.tb) > 0.0) { p->stop = MFT_STOP_CLOSED; break; }
        }
        memcpy(w.ya, w.yb, sizeof(double) * n1);
        memcpy(w.ta, w.tb, sizeof(double) * n1);
        ca = cb;
        if (iters <= 3) ds = ds * 1.5 < w.o.ds_max ? ds * 1.5 : w.o.ds_max;
        else if (iters >= 7) ds = ds * 0.6 > w.o.ds_min ? ds * 0.6 : w.o.ds_min;
    }
    if (p->stop == MFT_STOP_NONE) p->stop = MFT_STOP_STEPS;
    p->nsolves = w.nsolves;
    MFT_FREE(mem, pb->alloc_ctx);
    return p->status;
}

MFT__DEF mft_result mft_continue_problem(const mft_cont_problem *pb, double lambda0, const double *x0,
                                         const mft_cont_opts *opts, mft_path *p)
{
    mft_cont_opts o;
    double *y;
    int st;
    if (!pb || !x0 || !p || !p->pt || !pb->residual || pb->nx < 1 || pb->nq < 1 || pb->nq > pb->nx) return MFT_ERR_ARG;
    if (pb->nx != p->nx) { p->status = MFT_ERR_ARG; return MFT_ERR_ARG; }
    if (!mft__finite(lambda0) || !mft__finite(pb->h_lambda)) return MFT_ERR_NONFINITE;
    o = opts ? *opts : mft_cont_opts_default();
    st = mft__cont_opts_check(&o);
    if (st != MFT_OK) { p->status = st; return (mft_result)st; }
    y = (double *)MFT_MALLOC(sizeof(double) * ((size_t)pb->nx + 1), pb->alloc_ctx);
    if (!y) { p->status = MFT_ERR_NOMEM; return MFT_ERR_NOMEM; }
    memcpy(y, x0, sizeof(double) * (size_t)pb->nx);
    y[pb->nx] = lambda0;
    st = mft__cont_run(pb, y, NULL, &o, p);
    MFT_FREE(y, pb->alloc_ctx);
    return (mft_result)st;
}

/* ---- the MFT model as a continuation problem ---- */
typedef struct mft__cctx {
    const mft_model *M;
    mft_model *Mw;          /* private copy for MFT_PARAM_USER */
    mft_cont_param par;
    int control, nx;
    void *swork;            /* mft_stability workspace */
    const double *jbuf;     /* where the last residual with a Jacobian wrote it, */
    double jlam, *jx;       /* at (jlam, jx); jbuf NULL: none (the driver's w->J
                               keeps it until its next evaluation with J) */
} mft__cctx;

static const mft_model *mft__cctx_at(mft__cctx *c, double lam, mft_load *L, int *st)
{
    *L = c->par.load;
    L->control = c->control;
    *st = MFT_OK;
    switch (c->par.kind) {
    case MFT_PARAM_FZ: L->Fz = lam; break;
    case MFT_PARAM_FS: L->Fs = lam; break;
    case MFT_PARAM_M: L->M = lam; break;
    case MFT_PARAM_UZ: L->uz = lam; break;
    default:
        *st = c->par.set(c->par.user, lam, c->Mw, L);
        L->control = c->control;
        return c->Mw;
    }
    return c->M;
}

static int mft__cctx_residual(void *u, double lam, const double *x, double *r, double *J)
{
    mft__cctx *c = (mft__cctx *)u;
    mft_load L;
    int st;
    const mft_model *M = mft__cctx_at(c, lam, &L, &st);
    if (st != MFT_OK) return st;
    if (J) c->jbuf = NULL;
    st = mft_residual(M, &L, x, r, J);
    if (J && st == MFT_OK) { c->jbuf = J; c->jlam = lam; memcpy(c->jx, x, sizeof(double) * (size_t)c->nx); }
    return st;
}

/* dR/dlambda: under displacement control lambda = uz enters the last row
 * only (-1); a load enters R affinely: R(lambda + 1) - R(lambda). */
static int mft__cctx_dlambda(void *u, double lam, const double *x, const double *r, double *rl)
{
    mft__cctx *c = (mft__cctx *)u;
    int i, st;
    if (c->par.kind == MFT_PARAM_UZ) {
        for (i = 0; i < c->nx; ++i) rl[i] = 0.0;
        rl[c->nx - 1] = -1.0;
        return MFT_OK;
    }
    st = mft__cctx_residual(u, lam + 1.0, x, rl, NULL);
    if (st == MFT_OK) for (i = 0; i < c->nx; ++i) rl[i] -= r[i];
    return st;
}

static int mft__cctx_stability(void *u, double lam, const double *x, int *stable, int *nneg, int *ndof,
                               double *min_eig, unsigned long long *active, double *dir)
{
    mft__cctx *c = (mft__cctx *)u;
    mft_load L;
    mft_stability_info si;
    int st, known;
    const mft_model *M = mft__cctx_at(c, lam, &L, &st);
    if (st != MFT_OK) return st;
    /* the Jacobian the corrector evaluated at this point, if it was the last */
    known = c->jbuf && c->jlam == lam && memcmp(c->jx, x, sizeof(double) * (size_t)c->nx) == 0;
    st = mft__stability_at(M, &L, x, known ? c->jbuf : NULL, &si, dir, 0, active, c->swork);
    if (st != MFT_OK) return st;
    *stable = si.stable;
    *ndof = si.ndof;
    *min_eig = si.min_eig;
    *nneg = mft__cont_nneg(&si);
    return MFT_OK;
}

static void mft__cctx_annotate(void *u, double lam, const double *x, mft_path_point *pt)
{
    mft__cctx *c = (mft__cctx *)u;
    mft_load L;
    mft_end e;
    int st, bits[2 * MFT_MAX_MODULES], nb;
    const mft_model *M = mft__cctx_at(c, lam, &L, &st);
    mft_end_outputs(M, x, &e);
    pt->end_uz = e.uz;
    pt->reaction = c->control == MFT_CONTROL_DISP ? -x[c->nx - 1] : L.Fz;
    nb = mft_fold_states(M, x, bits);
    mft_state_label(bits, nb, pt->label);
}

/* Set up the context and problem; mem receives what must be freed. */
static int mft__cctx_init(mft__cctx *c, mft_cont_problem *pb, const mft_model *M, const mft_cont_param *par, void **mem)
{
    int nx;
    size_t sw;
    *mem = NULL;
    if (!M || !par) return MFT_ERR_ARG;
    if (par->kind < MFT_PARAM_FZ || par->kind > MFT_PARAM_USER) return MFT_ERR_ARG;
    if (par->kind == MFT_PARAM_USER && !par->set) return MFT_ERR_ARG;
    if (par->kind == MFT_PARAM_USER && par->load.control != MFT_CONTROL_FORCE && par->load.control != MFT_CONTROL_DISP)
        return MFT_ERR_ARG;
    memset(c, 0, sizeof *c);
    c->M = M;
    c->par = *par;
    c->control = par->kind == MFT_PARAM_UZ ? MFT_CONTROL_DISP
               : par->kind == MFT_PARAM_USER ? par->load.control : MFT_CONTROL_FORCE;
    if (par->kind != MFT_PARAM_UZ && par->kind != MFT_PARAM_USER && par->load.control == MFT_CONTROL_DISP)
        return MFT_ERR_ARG; /* a force parameter under displacement control */
    nx = mft_model_nx(M, c->control);
    c->nx = nx;
    sw = (mft_stability_workspace_size(nx) + 15) / 16 * 16;
    *mem = MFT_MALLOC(sw + (sizeof(mft_model) + 15) / 16 * 16 + sizeof(double) * (size_t)nx, M->alloc_ctx);
    if (!*mem) return MFT_ERR_NOMEM;
    c->swork = *mem;
    c->Mw = (mft_model *)(void *)((char *)*mem + sw);
    c->jx = (double *)(void *)((char *)*mem + sw + (sizeof(mft_model) + 15) / 16 * 16);
    memcpy(c->Mw, M, sizeof *M);
    memset(pb, 0, sizeof *pb);
    pb->nx = nx;
    pb->nq = M->nq;
    pb->residual = mft__cctx_residual;
    pb->stability = mft__cctx_stability;
    pb->annotate = mft__cctx_annotate;
    pb->h_lambda = par->kind == MFT_PARAM_USER ? 0.0 : 1.0; /* the loads enter R affinely: exact */
    pb->dlambda = par->kind == MFT_PARAM_USER ? NULL : mft__cctx_dlambda;
    pb->user = c;
    pb->alloc_ctx = M->alloc_ctx;
    return MFT_OK;
}

MFT__DEF mft_result mft_continue(const mft_model *M, const mft_cont_param *par, double lambda0, const double *x0,
                                 const mft_cont_opts *opts, mft_path *p)
{
    mft__cctx c;
    mft_cont_problem pb;
    void *mem;
    int st;
    if (!M || !par || !x0 || !p || !p->pt) return MFT_ERR_ARG;
    st = mft__cctx_init(&c, &pb, M, par, &mem);
    if (st != MFT_OK) { if (mem) MFT_FREE(mem, M->alloc_ctx); p->status = st; return (mft_result)st; }
    st = mft_continue_problem(&pb, lambda0, x0, opts, p);
    MFT_FREE(mem, M->alloc_ctx);
    return (mft_result)st;
}

MFT__DEF mft_result mft_cont_solve(const mft_model *M, const mft_cont_param *par, double lambda, double *x,
                                   const mft_cont_opts *opts, int *iterations)
{
    mft__cctx c;
    mft_cont_problem pb;
    mft_cont_opts o;
    mft__cw w;
    void *mem, *wmem;
    int st, it = 0;
    if (iterations) *iterations = 0;
    if (!M || !par || !x) return MFT_ERR_ARG;
    if (!mft__finite(lambda)) return MFT_ERR_NONFINITE;
    o = opts ? *opts : mft_cont_opts_default();
    st = mft__cont_opts_check(&o);
    if (st != MFT_OK) return (mft_result)st;
    st = mft__cctx_init(&c, &pb, M, par, &mem);
    if (st != MFT_OK) { if (mem) MFT_FREE(mem, M->alloc_ctx); return (mft_result)st; }
    wmem = mft__cw_open(&w, &pb, &o);
    if (!wmem) { MFT_FREE(mem, M->alloc_ctx); return MFT_ERR_NOMEM; }
    memcpy(w.ya, x, sizeof(double) * (size_t)pb.nx);
    w.ya[pb.nx] = lambda;
    st = mft__cont_fixed(&w, w.ya, &it);
    memcpy(x, w.ya, sizeof(double) * (size_t)pb.nx);
    if (iterations) *iterations = it;
    MFT_FREE(wmem, M->alloc_ctx);
    MFT_FREE(mem, M->alloc_ctx);
    return (mft_result)st;
}

MFT__DEF mft_result mft_continue_branch(const mft_model *M, const mft_cont_param *par, const mft_path *from, int k, int sign,
                                        const mft_cont_opts *opts, mft_path *p)
{
    mft__cctx c;
    mft_cont_problem pb;
    mft_cont_opts o;
    void *mem;
    double *y, *t, nrm = 0.0;
    int st, i;
    if (!M || !par || !from || !p || !p->pt || !from->pt || k < 0 || k >= from->count || (sign != 1 && sign != -1))
        return MFT_ERR_ARG;
    if (from->pt[k].kind != MFT_PT_BRANCH || from->nx != p->nx) return MFT_ERR_ARG;
    o = opts ? *opts : mft_cont_opts_default();
    st = mft__cont_opts_check(&o);
    if (st != MFT_OK) return (mft_result)st;
    st = mft__cctx_init(&c, &pb, M, par, &mem);
    if (st != MFT_OK) { if (mem) MFT_FREE(mem, M->alloc_ctx); return (mft_result)st; }
    if (pb.nx != from->nx) { MFT_FREE(mem, M->alloc_ctx); return MFT_ERR_ARG; }
    y = (double *)MFT_MALLOC(sizeof(double) * 2 * ((size_t)pb.nx + 1), M->alloc_ctx);
    if (!y) { MFT_FREE(mem, M->alloc_ctx); return MFT_ERR_NOMEM; }
    t = y + pb.nx + 1;
    memcpy(y, from->pt[k].x, sizeof(double) * (size_t)pb.nx);
    y[pb.nx] = from->pt[k].lambda;
    for (i = 0; i <= pb.nx; ++i) t[i] = 0.0;
    /* the critical mode (q block) with dlambda = 0: the reduced-Hessian
     * eigenvector whose eigenvalue is nearest zero (the one that crossed;
     * on an unstable branch not the smallest) */
    {
        mft_load L;
        mft_stability_info si;
        const mft_model *Mp = mft__cctx_at(&c, y[pb.nx], &L, &st);
        if (st == MFT_OK) st = mft__stability_at(Mp, &L, y, NULL, &si, t, 1, NULL, c.swork);
    }
    if (st == MFT_OK) {
        for (i = 0; i < pb.nq; ++i) nrm += t[i] * t[i];
        nrm = sqrt(nrm);
        if (!(nrm > 0.0)) st = MFT_ERR_SINGULAR;
        else for (i = 0; i < pb.nq; ++i) t[i] *= sign / nrm;
    }
    if (st == MFT_OK) st = mft__cont_run(&pb, y, t, &o, p);
    else p->status = st;
    MFT_FREE(y, M->alloc_ctx);
    MFT_FREE(mem, M->alloc_ctx);
    return (mft_result)st;
}

#define MFT__CONT_JUMP_ITER 20000
MFT__DEF mft_result mft_cont_jump(const mft_model *M, const mft_cont_param *par, const mft_path *path, int k,
                                  double rel_overload, double *xt, double *lam_out)
{
    mft__cctx c;
    mft_cont_problem pb;
    mft_load L;
    mft_stability_info si;
    void *mem;
    const mft_path_point *pt;
    double lam, dl, dmax = 0.0;
    int st, i, nb;
    if (!M || !par || !path || !path->pt || !xt || !lam_out || k < 1 || k >= path->count) return MFT_ERR_ARG;
    pt = &path->pt[k];
    if (pt->kind != MFT_PT_FOLD) return MFT_ERR_ARG;
    if (!(rel_overload > 0.0)) rel_overload = 1e-6;
    if (!mft__finite(rel_overload)) return MFT_ERR_NONFINITE;
    st = mft__cctx_init(&c, &pb, M, par, &mem);
    if (st != MFT_OK) { if (mem) MFT_FREE(mem, M->alloc_ctx); return (mft_result)st; }
    if (pb.nx != path->nx) { MFT_FREE(mem, M->alloc_ctx); return MFT_ERR_ARG; }
    /* loading direction: the side the path came from */
    dl = pt->lambda >= path->pt[k - 1].lambda ? 1.0 : -1.0;
    lam = pt->lambda + dl * rel_overload * (fabs(pt->lambda) > 1e-3 ? fabs(pt->lambda) : 1e-3);
    /* perturb toward the side beyond the fold (the next traced point) */
    nb = k + 1 < path->count ? k + 1 : k;
    for (i = 0; i < pb.nq; ++i) if (fabs(path->pt[nb].x[i] - pt->x[i]) > dmax) dmax = fabs(path->pt[nb].x[i] - pt->x[i]);
    memcpy(xt, pt->x, sizeof(double) * (size_t)pb.nx);
    if (dmax > 0.0) for (i = 0; i < pb.nq; ++i) xt[i] += 1e-3 * (path->pt[nb].x[i] - pt->x[i]) / dmax;
    {
        const mft_model *Mp = mft__cctx_at(&c, lam, &L, &st);
        /* the flow from a limit point passes the ghost of the vanished
         * equilibrium slowly (docs/MODEL.md §15): a long relaxation budget */
        mft_sweep_opts so = mft_sweep_opts_default();
        int stab = 0;
        so.newton.max_iter = MFT__CONT_JUMP_ITER;
        if (st == MFT_OK) st = mft_relax_stable(Mp, &L, xt, &so, &stab, &si, NULL);
        if (st == MFT_OK && !stab) st = MFT_ERR_NOT_CONVERGED; /* ended on a saddle */
        if (st == MFT_OK) {
            /* polish to the Newton tolerance (the relaxation stops looser) */
            mft_newton_opts no = mft_newton_opts_default();
            mft_solve_info inf;
            double *x2 = (double *)MFT_MALLOC(sizeof(double) * (size_t)pb.nx, M->alloc_ctx);
            if (x2) {
                memcpy(x2, xt, sizeof(double) * (size_t)pb.nx);
                no.no_fallback = 1;
                if (mft_newton(Mp, &L, x2, &no, &inf, NULL) == MFT_OK) memcpy(xt, x2, sizeof(double) * (size_t)pb.nx);
                MFT_FREE(x2, M->alloc_ctx);
            }
        }
    }
    *lam_out = lam;
    MFT_FREE(mem, M->alloc_ctx);
    return (mft_result)st;
}

/* 15 >>dynamic */
/* Inertia. A "jet" carries a homogeneous 3x3 transform P(q) together with its
 * partials dP[i] (all nq coordinates), its first and second derivatives along
 * a direction v (Pd, Pdd) and the derivative of the partials along v (dPd).
 * The chain factors of section 8 and the local element transform (the affine
 * form of mft__local_point) are multiplied in with the product rule. */
typedef struct mft__jet {
    double P[9], Pd[9], Pdd[9];
    double dP[4 * MFT_MAX_MODULES][9];
    double dPd[4 * MFT_MAX_MODULES][9];
    double dPdd[4 * MFT_MAX_MODULES][9]; /* partials of Pdd (inertia Jacobian only) */
    unsigned char live[4 * MFT_MAX_MODULES]; /* 1 where dP, dPd or dPdd may be nonzero */
} mft__jet;

/* The chain as stored by the inertia Jacobian (per module). */
typedef struct mft__irev {
    mft__factor C;     /* chain factor between module m and m + 1            */
    mft__factor L[2];  /* element factors of module m                         */
    double pre[9];     /* product of the chain factors upstream of module m  */
    double W[2][9];    /* weights of the two elements                        */
    double A[9];       /* sum over downstream elements of (factors) W         */
} mft__irev;

static void mft__jet_identity(mft__jet *J, int nq)
{
    memset(J->P, 0, sizeof J->P);
    memset(J->Pd, 0, sizeof J->Pd);
    memset(J->Pdd, 0, sizeof J->Pdd);
    memset(J->dP, 0, sizeof(double) * 9 * (size_t)nq);
    memset(J->dPd, 0, sizeof(double) * 9 * (size_t)nq);
    memset(J->dPdd, 0, sizeof(double) * 9 * (size_t)nq);
    memset(J->live, 0, (size_t)nq);
    J->P[0] = J->P[4] = J->P[8] = 1.0;
}

/* want: bit 1 copies dPd, bit 2 dPdd */
static void mft__jet_copy(mft__jet *d, const mft__jet *s, int nq, int want)
{
    memcpy(d->P, s->P, sizeof s->P);
    memcpy(d->Pd, s->Pd, sizeof s->Pd);
    memcpy(d->Pdd, s->Pdd, sizeof s->Pdd);
    memcpy(d->dP, s->dP, sizeof(double) * 9 * (size_t)nq);
    if (want & 1) memcpy(d->dPd, s->dPd, sizeof(double) * 9 * (size_t)nq);
    if (want & 2) memcpy(d->dPdd, s->dPdd, sizeof(double) * 9 * (size_t)nq);
    memcpy(d->live, s->live, (size_t)nq);
}

static void mft__mat3_addmul(const double *A, const double *B, double c, double *C)
{
    double T[9];
    int k;
    mft__mat3_mul(A, B, T);
    for (k = 0; k < 9; ++k) C[k] += c * T[k];
}

/* J <- J * f. v (nq) may be NULL (no directional parts); want_dpd: update dPd.
 * dFdd (may be NULL): the partials of Fdd = d2F[v, v] in the factor's own
 * coordinates; with it (and v, want_dpd) dPdd is updated too, by the product
 * rule on Pdd' = Pdd F + 2 Pd Fd + P Fdd. */
static void mft__jet_mul3(mft__jet *J, const mft__factor *f, const double *v, int nq, int want_dpd,
                          const double (*dFdd)[9])
{
    double Fd[9], Fdd[9], dFd[4][9], T[9];
    int a, b, i, k;
    memset(Fd, 0, sizeof Fd); memset(Fdd, 0, sizeof Fdd); memset(dFd, 0, sizeof dFd);
    if (v)
        for (a = 0; a < f->nv; ++a) {
            double va = v[f->idx[a]];
            for (k = 0; k < 9; ++k) Fd[k] += f->dF[a][k] * va;
            for (b = 0; b < f->nv; ++b) {
                double vb = v[f->idx[b]];
                for (k = 0; k < 9; ++k) {
                    dFd[a][k] += f->d2F[a][b][k] * vb;
                    Fdd[k] += f->d2F[a][b][k] * va * vb;
                }
            }
        }
    if (v && want_dpd && dFdd) { /* before dPd, Pd, Pdd and dP change */
        for (i = 0; i < nq; ++i) {
            if (!J->live[i]) continue;
            mft__mat3_mul(J->dPdd[i], f->F, T);
            mft__mat3_addmul(J->dPd[i], Fd, 2.0, T);
            mft__mat3_addmul(J->dP[i], Fdd, 1.0, T);
            memcpy(J->dPdd[i], T, sizeof T);
        }
        for (a = 0; a < f->nv; ++a) {
            double *D3 = J->dPdd[f->idx[a]];
            mft__mat3_addmul(J->Pdd, f->dF[a], 1.0, D3);
            mft__mat3_addmul(J->Pd, dFd[a], 2.0, D3);
            mft__mat3_addmul(J->P, dFdd[a], 1.0, D3);
        }
    }
    if (v && want_dpd) {
        for (i = 0; i < nq; ++i) {
            if (!J->live[i]) continue;
            mft__mat3_mul(J->dPd[i], f->F, T);
            mft__mat3_addmul(J->dP[i], Fd, 1.0, T);
            memcpy(J->dPd[i], T, sizeof T);
        }
        for (a = 0; a < f->nv; ++a) {
            mft__mat3_addmul(J->Pd, f->dF[a], 1.0, J->dPd[f->idx[a]]);
            mft__mat3_addmul(J->P, dFd[a], 1.0, J->dPd[f->idx[a]]);
        }
    }
    if (v) {
        mft__mat3_mul(J->Pdd, f->F, T);
        mft__mat3_addmul(J->Pd, Fd, 2.0, T);
        mft__mat3_addmul(J->P, Fdd, 1.0, T);
        memcpy(J->Pdd, T, sizeof T);
        mft__mat3_mul(J->Pd, f->F, T);
        mft__mat3_addmul(J->P, Fd, 1.0, T);
        memcpy(J->Pd, T, sizeof T);
    }
    for (i = 0; i < nq; ++i) if (J->live[i]) mft__mat3_mul(J->dP[i], f->F, J->dP[i]);
    for (a = 0; a < f->nv; ++a) { mft__mat3_addmul(J->P, f->dF[a], 1.0, J->dP[f->idx[a]]); J->live[f->idx[a]] = 1; }
    mft__mat3_mul(J->P, f->F, J->P);
}

static void mft__jet_mul(mft__jet *J, const mft__factor *f, const double *v, int nq, int want_dpd)
{
    mft__jet_mul3(J, f, v, nq, want_dpd, NULL);
}

/* Local transform of element e of module m: r_loc = L [r0; 1], the affine
 * form of mft__local_point for every handedness (docs/MODEL.md §4):
 *   own = R(al)(r0 - pv) + pv + t_own,  al = sig*phi_e, pv = (0, 0) or (0, H),
 *   loc = D own + o,  D = diag(lin) and o the mirror of mft__mirror,
 * so L = [D R(al), D (pv - R(al) pv + t_own) + o; 0 0 1]. t_own = (u, 0) under
 * the literal chain and 0 under the clamped chain (§5). The previous version
 * wrote D R(al) as R(phi) diag(1, sig), which is right for the s-mirror
 * (D = diag(1,-1)) but not for the z-mirror (D = diag(-1,1)). */
static void mft__elem_factor(const mft_model *M, const double *q, int m, int e, mft__factor *f)
{
    int sg = M->sig[m], ip = e == 1 ? MFT__IP1(m) : MFT__IP2(m), r, k;
    double al = sg * q[ip], c = cos(al), s = sin(al), pv = e == 1 ? 0.0 : M->H;
    double D[2], o0 = M->mir[m] == 2 ? M->l : 0.0, uo = mft__own_u(M, q, m);
    /* R(al), dR/dal, d2R/dal2 (row-major 2x2) */
    double R0[4], R1[4], R2[4];
    D[0] = M->mir[m] == 2 ? -1.0 : 1.0;
    D[1] = M->mir[m] == 1 ? -1.0 : 1.0;
    R0[0] = c;  R0[1] = -s; R0[2] = s;  R0[3] = c;
    R1[0] = -s; R1[1] = -c; R1[2] = c;  R1[3] = -s;
    R2[0] = -c; R2[1] = s;  R2[2] = -s; R2[3] = -c;
    memset(f, 0, sizeof *f);
    f->nv = 2;
    f->idx[0] = ip; f->idx[1] = MFT__IU(m);
    for (r = 0; r < 2; ++r) {
        for (k = 0; k < 2; ++k) {
            f->F[3 * r + k] = D[r] * R0[2 * r + k];
            f->dF[0][3 * r + k] = D[r] * sg * R1[2 * r + k];
            f->d2F[0][0][3 * r + k] = D[r] * R2[2 * r + k];
        }
        /* translation: D (pv_r - (R pv)_r + t_own_r) + o_r, (R pv)_r = R[r][1] pv */
        f->F[3 * r + 2] = D[r] * ((r == 1 ? pv : 0.0) - R0[2 * r + 1] * pv + (r == 0 ? uo : 0.0)) +
                          (r == 0 ? o0 : 0.0);
        f->dF[0][3 * r + 2] = -D[r] * sg * R1[2 * r + 1] * pv;
        f->d2F[0][0][3 * r + 2] = -D[r] * R2[2 * r + 1] * pv;
    }
    f->dF[1][2] = M->chain == MFT_CHAIN_LITERAL ? D[0] : 0.0;
    f->F[8] = 1.0;
}

static void mft__poly_moments(const double (*p)[2], int n, double S[9])
{
    double A = 0.0, Sz = 0.0, Ss = 0.0, Izz = 0.0, Iss = 0.0, Izs = 0.0;
    int i;
    for (i = 0; i < n; ++i) {
        const double *a = p[i], *b = p[(i + 1) % n];
        double c = a[0] * b[1] - b[0] * a[1];
        A += c;
        Sz += (a[0] + b[0]) * c;
        Ss += (a[1] + b[1]) * c;
        Izz += (a[0] * a[0] + a[0] * b[0] + b[0] * b[0]) * c;
        Iss += (a[1] * a[1] + a[1] * b[1] + b[1] * b[1]) * c;
        Izs += (a[0] * b[1] + 2.0 * a[0] * a[1] + 2.0 * b[0] * b[1] + b[0] * a[1]) * c;
    }
    A *= 0.5; Sz /= 6.0; Ss /= 6.0; Izz /= 12.0; Iss /= 12.0; Izs /= 24.0;
    if (A < 0.0) { A = -A; Sz = -Sz; Ss = -Ss; Izz = -Izz; Iss = -Iss; Izs = -Izs; }
    S[0] = Izz; S[1] = Izs; S[2] = Sz;
    S[3] = Izs; S[4] = Iss; S[5] = Ss;
    S[6] = Sz;  S[7] = Ss;  S[8] = A;
}

MFT__DEF mft_result mft_element_moments(const mft_model *M, int e, double S[9])
{
    double p[4][2];
    static const int n1[4] = {MFT_NODE_A, MFT_NODE_B, MFT_NODE_C, MFT_NODE_D};
    static const int n2[3] = {MFT_NODE_E, MFT_NODE_F, MFT_NODE_G};
    int i, n = e == 1 ? 4 : 3;
    if (!S) return MFT_ERR_ARG;
    if (!M || (e != 1 && e != 2)) { for (i = 0; i < 9; ++i) S[i] = 0.0 * HUGE_VAL; return MFT_ERR_ARG; }
    for (i = 0; i < n; ++i) {
        int nd = e == 1 ? n1[i] : n2[i];
        p[i][0] = M->node0[nd][0];
        p[i][1] = M->node0[nd][1];
    }
    mft__poly_moments((const double (*)[2])p, n, S);
    return MFT_OK;
}

/* What mft__dyn_kin accumulates (NULL pointers are skipped). */
typedef struct mft__dynk {
    const double *v;   /* (nq) velocity / direction, or NULL                    */
    const double *acc; /* (nq) acceleration, or NULL                            */
    double        mu;
    double       *Mq;  /* (nq*nq) += M                                           */
    double       *dMv; /* (nq*nq) += sum_k dM/dq_k v_k                           */
    double       *f;   /* (nq) += M acc + c(q, v)                                */
    double        T;   /* += 1/2 v^T M v                                         */
} mft__dynk;

/* sum_{r<2, b<3} (X S)[r][b] Y[r][b] for the top two rows of 3x3 X, Y. */
static double mft__trace_xsy(const double *X, const double *S, const double *Y)
{
    double s = 0.0;
    int r, a, b;
    for (r = 0; r < 2; ++r)
        for (a = 0; a < 3; ++a) {
            double xa = X[3 * r + a];
            if (xa == 0.0) continue;
            for (b = 0; b < 3; ++b) s += xa * S[3 * a + b] * Y[3 * r + b];
        }
    return s;
}

/* X (rows z, s of a 3x3) = mu D S for the top two rows of the 3x3 D. */
static void mft__xs6(const double *D, const double *S, double mu, double *X)
{
    int r;
    for (r = 0; r < 6; ++r) {
        int rr = 3 * (r / 3), cc = r % 3;
        X[r] = mu * (D[rr] * S[cc] + D[rr + 1] * S[3 + cc] + D[rr + 2] * S[6 + cc]);
    }
}

static double mft__dot6(const double *x, const double *y)
{
    return x[0] * y[0] + x[1] * y[1] + x[2] * y[2] + x[3] * y[3] + x[4] * y[4] + x[5] * y[5];
}

static void mft__dyn_kin(const mft_model *M, const double *q, mft__dynk *k, mft__jet *mod, mft__jet *el)
{
    int nq = M->nq, m, e, i, j, want_dpd = k->dMv != NULL;
    double S[2][9], Ga[9], xs[6 * 4 * MFT_MAX_MODULES], xds[6 * 4 * MFT_MAX_MODULES];
    int used[4 * MFT_MAX_MODULES], nu;
    mft_element_moments(M, 1, S[0]);
    mft_element_moments(M, 2, S[1]);
    mft__jet_identity(mod, nq);
    for (m = 0; m < M->N; ++m) {
        if (m > 0) {
            mft__factor f;
            mft__chain_factor(M, q, m - 1, &f);
            mft__jet_mul(mod, &f, k->v, nq, want_dpd);
        }
        for (e = 1; e <= 2; ++e) {
            mft__factor f;
            const double *Se = S[e - 1];
            mft__jet_copy(el, mod, nq, want_dpd);
            mft__elem_factor(M, q, m, e, &f);
            mft__jet_mul(el, &f, k->v, nq, want_dpd);
            nu = 0;
            for (i = 0; i < nq; ++i) if (el->live[i]) used[nu++] = i;
            if (k->Mq || k->dMv) {
                /* bilinear pair sums: X_a = mu dP_a S once per a, then dot products */
                for (i = 0; i < nu; ++i) {
                    mft__xs6(el->dP[used[i]], Se, k->mu, xs + 6 * i);
                    if (k->dMv) mft__xs6(el->dPd[used[i]], Se, k->mu, xds + 6 * i);
                }
                for (i = 0; i < nu; ++i)
                    for (j = 0; j < nu; ++j) {
                        int a = used[i], b = used[j];
                        if (k->Mq) k->Mq[a * nq + b] += mft__dot6(xs + 6 * i, el->dP[b]);
                        if (k->dMv)
                            k->dMv[a * nq + b] += mft__dot6(xds + 6 * i, el->dP[b]) + mft__dot6(xs + 6 * i, el->dPd[b]);
                    }
            }
            if (k->f) {
                memset(Ga, 0, sizeof Ga);
                if (k->acc)
                    for (i = 0; i < nu; ++i) {
                        int a = used[i], r;
                        for (r = 0; r < 6; ++r) Ga[r] += k->acc[a] * el->dP[a][r];
                    }
                if (k->v) for (i = 0; i < 6; ++i) Ga[i] += el->Pdd[i];
                for (i = 0; i < nu; ++i) k->f[used[i]] += k->mu * mft__trace_xsy(el->dP[used[i]], Se, Ga);
            }
            if (k->v) k->T += 0.5 * k->mu * mft__trace_xsy(el->Pd, Se, el->Pd);
        }
    }
}

static double mft__dyn_mu(double mu) { return mu > 0.0 ? mu : MFT_DYN_MU_DEFAULT; }

MFT__DEF size_t mft_inertia_workspace_size(const mft_model *M)
{
    if (mft_model_nx(M, MFT_CONTROL_FORCE) < 0) return 0;
    return 2 * sizeof(mft__jet) + sizeof(mft__irev) * (size_t)M->N + sizeof(double) * (size_t)M->nq;
}

MFT__DEF mft_result mft_mass_matrix(const mft_model *M, const double *q, double mu, double *Mq, double *dM, void *work)
{
    mft__jet *jets;
    mft__dynk k;
    int nq, i;
    if (!M || !q || mft_model_nx(M, MFT_CONTROL_FORCE) < 0 || !mft__in(mu, 0.0, 1e6)) return MFT_ERR_ARG;
    nq = M->nq;
    for (i = 0; i < nq; ++i) if (!mft__finite(q[i])) return MFT_ERR_NONFINITE;
    jets = (mft__jet *)mft__ws_begin(work, mft_inertia_workspace_size(M), M->alloc_ctx);
    if (!jets) return MFT_ERR_NOMEM;
    memset(&k, 0, sizeof k);
    k.mu = mft__dyn_mu(mu);
    if (Mq) {
        memset(Mq, 0, sizeof(double) * (size_t)nq * (size_t)nq);
        k.Mq = Mq;
        mft__dyn_kin(M, q, &k, &jets[0], &jets[1]);
    }
    if (dM) {
        double *dir = (double *)(void *)(jets + 2);
        int c;
        k.Mq = NULL;
        k.v = dir;
        for (c = 0; c < nq; ++c) {
            memset(dir, 0, sizeof(double) * (size_t)nq);
            dir[c] = 1.0;
            k.dMv = dM + (size_t)c * nq * nq;
            memset(k.dMv, 0, sizeof(double) * (size_t)nq * (size_t)nq);
            mft__dyn_kin(M, q, &k, &jets[0], &jets[1]);
        }
    }
    mft__ws_end(work, jets, M->alloc_ctx);
    if (Mq) for (i = 0; i < nq * nq; ++i) if (!mft__finite(Mq[i])) return MFT_ERR_NONFINITE;
    return MFT_OK;
}

MFT__DEF mft_result mft_kinetic_energy(const mft_model *M, const double *q, const double *v, double mu, double *T,
                                       void *work)
{
    mft__jet *jets;
    mft__dynk k;
    if (T) *T = 0.0 * HUGE_VAL; /* NaN until computed */
    if (!M || !q || !v || !T || mft_model_nx(M, MFT_CONTROL_FORCE) < 0 || !mft__in(mu, 0.0, 1e6)) return MFT_ERR_ARG;
    jets = (mft__jet *)mft__ws_begin(work, mft_inertia_workspace_size(M), M->alloc_ctx);
    if (!jets) return MFT_ERR_NOMEM;
    memset(&k, 0, sizeof k);
    k.mu = mft__dyn_mu(mu);
    k.v = v;
    mft__dyn_kin(M, q, &k, &jets[0], &jets[1]);
    mft__ws_end(work, jets, M->alloc_ctx);
    *T = k.T;
    return MFT_OK;
}

MFT__DEF mft_result mft_inertia_force(const mft_model *M, const double *q, const double *v, const double *a,
                                      double mu, double *f, void *work)
{
    mft__jet *jets;
    mft__dynk k;
    int i;
    if (!M || !q || !f || mft_model_nx(M, MFT_CONTROL_FORCE) < 0 || !mft__in(mu, 0.0, 1e6)) return MFT_ERR_ARG;
    for (i = 0; i < M->nq; ++i)
        if (!mft__finite(q[i]) || (v && !mft__finite(v[i])) || (a && !mft__finite(a[i]))) return MFT_ERR_NONFINITE;
    jets = (mft__jet *)mft__ws_begin(work, mft_inertia_workspace_size(M), M->alloc_ctx);
    if (!jets) return MFT_ERR_NOMEM;
    memset(&k, 0, sizeof k);
    memset(f, 0, sizeof(double) * (size_t)M->nq);
    k.mu = mft__dyn_mu(mu);
    k.v = v;
    k.acc = a;
    k.f = f;
    mft__dyn_kin(M, q, &k, &jets[0], &jets[1]);
    mft__ws_end(work, jets, M->alloc_ctx);
    for (i = 0; i < M->nq; ++i) if (!mft__finite(f[i])) return MFT_ERR_NONFINITE;
    return MFT_OK;
}

/* Inertia Jacobian (docs/DYNAMICS.md §2). f_i = mu sum_e tr(dP_i S_e G_e'^T),
 * G_e = sum_a acc_a dP_a + Pdd the acceleration of element e (rows z, s), so
 *   df_i/dq_k = mu sum_e [tr(d2P_ik S G'^T) + tr(dP_i S (d2P[acc,k] + d3P[v,v,k])^T)],
 *   df_i/dv_k = 2 mu sum_e tr(dP_i S d2P[v,k]^T),  df/dacc = M.
 * The second group comes from two jet passes (directions v and acc); the
 * first, the Hessian of phi(q) = sum_e tr(P_e(q) W_e) at fixed weights
 * W_e = mu S_e G_e'^T, from one backward sweep over the stored chain. */

static size_t mft__irev_size(const mft_model *M) { return sizeof(mft__irev) * (size_t)M->N; }

static double mft__tr3(const double *X, const double *Y)
{
    double s = 0.0;
    int r, c;
    for (r = 0; r < 3; ++r)
        for (c = 0; c < 3; ++c) s += X[3 * r + c] * Y[3 * c + r];
    return s;
}

static void mft__inertia_factor(const mft_model *M, const double *q, int m, int e, mft__factor *f)
{
    if (e == 0) mft__chain_factor(M, q, m, f);
    else mft__elem_factor(M, q, m, e, f);
}

/* dFdd[a] = d/dq_a of d2F[v, v] for the factor's own coordinates: central
 * differences of the analytic second derivatives (section 8 gives no third
 * derivatives), step 1e-4 (1 + |q_a|); qs: nq scratch. */
static void mft__inertia_d3(const mft_model *M, const double *q, int m, int e, const mft__factor *f,
                            const double *v, double dFdd[4][9], double *qs)
{
    int a, b, c, k, sgn;
    memcpy(qs, q, sizeof(double) * (size_t)M->nq);
    for (a = 0; a < f->nv; ++a) {
        int i = f->idx[a];
        double d = 1e-4 * (1.0 + fabs(q[i]));
        memset(dFdd[a], 0, sizeof dFdd[a]);
        for (sgn = -1; sgn <= 1; sgn += 2) {
            mft__factor g;
            qs[i] = q[i] + sgn * d;
            mft__inertia_factor(M, qs, m, e, &g);
            for (b = 0; b < g.nv; ++b)
                for (c = 0; c < g.nv; ++c) {
                    double w = sgn * v[g.idx[b]] * v[g.idx[c]] / (2.0 * d);
                    for (k = 0; k < 9; ++k) dFdd[a][k] += w * g.d2F[b][c][k];
                }
        }
        qs[i] = q[i];
    }
}

/* One jet pass along dir: J[i*ld+k] += mu sum_e tr(dP_i S (cM dP_k + cv dPd_k
 * + c3 dPdd_k)^T) over live i, k (c3 != 0 needs third derivatives: dir = v).
 * rv (may be NULL) receives the factors, upstream products and weights
 * W_e = mu S_e G_e'^T, G_e = sum_a acc_a dP_a + Pdd. */
static void mft__inertia_pass(const mft_model *M, const double *q, const double *dir, const double *acc, double mu,
                              double cM, double cv, double c3, double *J, int ld, mft__jet *mod, mft__jet *el,
                              mft__irev *rv, double *qs)
{
    int nq = M->nq, m, e, i, j, r, want = dir ? (c3 != 0.0 ? 3 : 1) : 0;
    double S[2][9], dFdd[4][9], xs[6 * 4 * MFT_MAX_MODULES], ys[6 * 4 * MFT_MAX_MODULES];
    int used[4 * MFT_MAX_MODULES], nu;
    mft_element_moments(M, 1, S[0]);
    mft_element_moments(M, 2, S[1]);
    mft__jet_identity(mod, nq);
    for (m = 0; m < M->N; ++m) {
        mft__factor f;
        if (m > 0) {
            mft__chain_factor(M, q, m - 1, &f);
            if (want & 2) mft__inertia_d3(M, q, m - 1, 0, &f, dir, dFdd, qs);
            mft__jet_mul3(mod, &f, dir, nq, want & 1, want & 2 ? (const double (*)[9])dFdd : NULL);
            if (rv) rv[m - 1].C = f;
        }
        if (rv) memcpy(rv[m].pre, mod->P, sizeof mod->P);
        for (e = 1; e <= 2; ++e) {
            const double *Se = S[e - 1];
            mft__jet_copy(el, mod, nq, want);
            mft__elem_factor(M, q, m, e, &f);
            if (want & 2) mft__inertia_d3(M, q, m, e, &f, dir, dFdd, qs);
            mft__jet_mul3(el, &f, dir, nq, want & 1, want & 2 ? (const double (*)[9])dFdd : NULL);
            nu = 0;
            for (i = 0; i < nq; ++i) if (el->live[i]) used[nu++] = i;
            /* the pair sum is bilinear: X_a = mu dP_a S (rows z, s) once per a,
             * Y_b = cM dP_b + cv dPd_b + c3 dPdd_b once per b, then a dot product */
            for (i = 0; i < nu; ++i) {
                const double *dp = el->dP[used[i]], *pd = el->dPd[used[i]], *pdd = el->dPdd[used[i]];
                double *X = xs + 6 * i, *Y = ys + 6 * i;
                mft__xs6(dp, Se, mu, X);
                for (r = 0; r < 6; ++r) Y[r] = cM * dp[r] + (cv != 0.0 ? cv * pd[r] : 0.0) + (c3 != 0.0 ? c3 * pdd[r] : 0.0);
            }
            for (i = 0; i < nu; ++i) {
                const double *X = xs + 6 * i;
                double *Jrow = J + (size_t)used[i] * ld;
                for (j = 0; j < nu; ++j) Jrow[used[j]] += mft__dot6(X, ys + 6 * j);
            }
            if (rv) {
                double G[9], *W = rv[m].W[e - 1];
                int c;
                rv[m].L[e - 1] = f;
                memset(G, 0, sizeof G);
                if (acc) for (i = 0; i < nu; ++i) for (r = 0; r < 6; ++r) G[r] += acc[used[i]] * el->dP[used[i]][r];
                if (dir) for (r = 0; r < 6; ++r) G[r] += el->Pdd[r];
                for (r = 0; r < 3; ++r) /* W = mu S G'^T, G' = G with row 2 zero */
                    for (c = 0; c < 3; ++c)
                        W[3 * r + c] = c < 2 ? mu * (Se[3 * r] * G[3 * c] + Se[3 * r + 1] * G[3 * c + 1] +
                                                     Se[3 * r + 2] * G[3 * c + 2]) : 0.0;
            }
        }
    }
}

/* J[ia*ld+ib] += x and, when sym, J[ib*ld+ia] += x. */
static void mft__inertia_put(double *J, int ld, int ia, int ib, double x, int sym)
{
    J[ia * ld + ib] += x;
    if (sym) J[ib * ld + ia] += x;
}

/* Hessian of phi(q) = sum_e tr(P_e W_e) at fixed W into J, from the stored
 * chain: same-factor pairs through d2F, pairs of factors a < b through
 * tr(pre_a dF_a ... dF_b (downstream sum A)). O(N nq) matrix products. */
static void mft__inertia_hess(const mft_model *M, mft__irev *rv, double *J, int ld)
{
    int N = M->N, m, e, a, al, be, n;
    double T[9], X[9], Y[9];
    for (m = N - 1; m >= 0; --m) {
        memset(rv[m].A, 0, sizeof rv[m].A);
        for (e = 0; e < 2; ++e) mft__mat3_addmul(rv[m].L[e].F, rv[m].W[e], 1.0, rv[m].A);
        if (m + 1 < N) mft__mat3_addmul(rv[m].C.F, rv[m + 1].A, 1.0, rv[m].A);
    }
    for (m = 0; m < N; ++m) {
        for (e = 0; e < 2; ++e) { /* element factor with itself */
            const mft__factor *f = &rv[m].L[e];
            for (al = 0; al < f->nv; ++al)
                for (be = 0; be < f->nv; ++be) {
                    mft__mat3_mul(rv[m].pre, f->d2F[al][be], T);
                    mft__inertia_put(J, ld, f->idx[al], f->idx[be], mft__tr3(T, rv[m].W[e]), 0);
                }
        }
        if (m + 1 >= N) continue;
        for (al = 0; al < rv[m].C.nv; ++al) {
            const mft__factor *f = &rv[m].C;
            int ia = f->idx[al];
            for (be = 0; be < f->nv; ++be) { /* chain factor with itself */
                mft__mat3_mul(rv[m].pre, f->d2F[al][be], T);
                mft__inertia_put(J, ld, ia, f->idx[be], mft__tr3(T, rv[m + 1].A), 0);
            }
            mft__mat3_mul(rv[m].pre, f->dF[al], X); /* pre_m dC_m, carried downstream */
            for (n = m + 1; n < N; ++n) {
                for (e = 0; e < 2; ++e)
                    for (be = 0; be < rv[n].L[e].nv; ++be) {
                        mft__mat3_mul(X, rv[n].L[e].dF[be], Y);
                        mft__inertia_put(J, ld, ia, rv[n].L[e].idx[be], mft__tr3(Y, rv[n].W[e]), 1);
                    }
                if (n + 1 < N) {
                    for (be = 0; be < rv[n].C.nv; ++be) {
                        mft__mat3_mul(X, rv[n].C.dF[be], Y);
                        mft__inertia_put(J, ld, ia, rv[n].C.idx[be], mft__tr3(Y, rv[n + 1].A), 1);
                    }
                    mft__mat3_mul(X, rv[n].C.F, X);
                }
            }
        }
    }
    (void)a;
}

/* J (ld) += cM M + cv df/dv (+ df/dq when wantq) at (q, v, acc); v, acc may
 * be NULL (zero). ws: two jets, N mft__irev, nq scratch doubles. */
static void mft__inertia_jac(const mft_model *M, const double *q, const double *v, const double *acc, double mu,
                             double cM, double cv, int wantq, double *J, int ld, void *ws)
{
    mft__jet *jets = (mft__jet *)ws;
    mft__irev *rv = (mft__irev *)(void *)(jets + 2);
    double *qs = (double *)(void *)((char *)rv + mft__irev_size(M));
    mft__inertia_pass(M, q, v, acc, mu, cM, v ? 2.0 * cv : 0.0, wantq && v ? 1.0 : 0.0, J, ld, &jets[0],
                      &jets[1], wantq ? rv : NULL, qs);
    if (!wantq) return;
    if (acc) mft__inertia_pass(M, q, acc, NULL, mu, 0.0, 1.0, 0.0, J, ld, &jets[0], &jets[1], NULL, qs);
    mft__inertia_hess(M, rv, J, ld);
}

MFT__DEF mft_result mft_inertia_jacobian(const mft_model *M, const double *q, const double *v, const double *a,
                                         double mu, double *Jq, double *Jv, void *work)
{
    void *ws;
    int nq, i;
    if (!M || !q || mft_model_nx(M, MFT_CONTROL_FORCE) < 0 || !mft__in(mu, 0.0, 1e6)) return MFT_ERR_ARG;
    nq = M->nq;
    for (i = 0; i < nq; ++i)
        if (!mft__finite(q[i]) || (v && !mft__finite(v[i])) || (a && !mft__finite(a[i]))) return MFT_ERR_NONFINITE;
    ws = mft__ws_begin(work, mft_inertia_workspace_size(M), M->alloc_ctx);
    if (!ws) return MFT_ERR_NOMEM;
    mu = mft__dyn_mu(mu);
    if (Jq) {
        memset(Jq, 0, sizeof(double) * (size_t)nq * (size_t)nq);
        mft__inertia_jac(M, q, v, a, mu, 0.0, 0.0, 1, Jq, nq, ws);
    }
    if (Jv) {
        memset(Jv, 0, sizeof(double) * (size_t)nq * (size_t)nq);
        if (v) mft__inertia_jac(M, q, v, NULL, mu, 0.0, 1.0, 0, Jv, nq, ws);
    }
    mft__ws_end(work, ws, M->alloc_ctx);
    for (i = 0; Jq && i < nq * nq; ++i) if (!mft__finite(Jq[i])) return MFT_ERR_NONFINITE;
    for (i = 0; Jv && i < nq * nq; ++i) if (!mft__finite(Jv[i])) return MFT_ERR_NONFINITE;
    return MFT_OK;
}

/* Fold damping: Rayleigh function 1/2 c int_0^L wdot^2 dx of a strip with
 * linear elongation; wdot(0) = a, wdot(L) = b => 1/2 c L (a^2 + ab + b^2)/3.
 * Force into f, d(force)/dv * scale into J (ld), returns the power. */
static double mft__dyn_damp_strip(const mft__sc *wa, const mft__sc *wb, double L, double c, const double *v,
                                  double *f, double *J, int ld, double scale)
{
    double a = 0.0, b = 0.0, k = c * L / 6.0;
    int i;
    for (i = 0; i < wa->n; ++i) a += wa->g[i] * v[wa->idx[i]];
    for (i = 0; i < wb->n; ++i) b += wb->g[i] * v[wb->idx[i]];
    if (f) { mft__acc_g(f, wa, k * (2.0 * a + b)); mft__acc_g(f, wb, k * (a + 2.0 * b)); }
    if (J) {
        mft__acc_hh(J, ld, wa, wa, 2.0 * k * scale);
        mft__acc_hh(J, ld, wa, wb, k * scale);
        mft__acc_hh(J, ld, wb, wa, k * scale);
        mft__acc_hh(J, ld, wb, wb, 2.0 * k * scale);
    }
    return 2.0 * k * (a * a + a * b + b * b);
}

static double mft__dyn_damping(const mft_model *M, const mft_dyn_opts *o, const double *q, const double *v,
                               double *f, double *J, int ld, double scale)
{
    double pw = 0.0;
    int m, j, p;
    for (m = 0; m < M->N; ++m) {
        mft__sc w0, wa;
        if (o->c_helic[m] == 0.0) continue;
        mft__module_w(M, q, m, 0, &w0);
        mft__module_w(M, q, m, 1, &wa);
        pw += mft__dyn_damp_strip(&w0, &wa, M->a, o->c_helic[m], v, f, J, ld, scale);
    }
    for (j = 0; j + 1 < M->N; ++j) {
        mft__sc wa[2], wb[2];
        double L[2];
        int np;
        if (o->c_circ[j] == 0.0) continue;
        np = mft__connector_pairs(M, q, j, wa, wb, L);
        for (p = 0; p < np; ++p) pw += mft__dyn_damp_strip(&wa[p], &wb[p], L[p], o->c_circ[j], v, f, J, ld, scale);
    }
    return pw;
}

/* The one place where dynamic options are resolved; derive = 1 also fills
 * the derived h_max (0 = the shortest output interval). */
static int mft__dyn_resolve(mft_dyn_opts *o, int derive, char *msg)
{
    int st, i, nout;
    if (!mft__in(o->t_end, 0.0, 1e12)) return mft__fail(msg, mft__finite(o->t_end) ? MFT_ERR_ARG : MFT_ERR_NONFINITE, "opts->t_end must be finite, in [0, 1e12] s (0 = default 1)");
    if (o->n_out < 0 || o->n_out > 100000000) return mft__fail(msg, MFT_ERR_ARG, "opts->n_out = %d: must lie in 0..1e8 (0 = default 100)", o->n_out);
    if (o->t_out) {
        if (o->n_t_out < 1 || o->n_t_out > 100000000) return mft__fail(msg, MFT_ERR_ARG, "opts->n_t_out = %d: must lie in 1..1e8 with t_out", o->n_t_out);
        for (i = 0; i < o->n_t_out; ++i)
            if (!mft__in(o->t_out[i], 0.0, 1e12) || o->t_out[i] <= (i ? o->t_out[i - 1] : 0.0))
                return mft__fail(msg, MFT_ERR_ARG, "opts->t_out[%d]: output times must be finite, > 0, <= 1e12 and increasing", i);
    } else if (o->n_t_out != 0) return mft__fail(msg, MFT_ERR_ARG, "opts->n_t_out = %d without opts->t_out", o->n_t_out);
    if (!mft__in(o->h_max, 0.0, 1e12)) return mft__fail(msg, mft__finite(o->h_max) ? MFT_ERR_ARG : MFT_ERR_NONFINITE, "opts->h_max must be finite and >= 0 (0 = the output interval)");
    if (o->max_halvings < 0 || o->max_halvings > 60) return mft__fail(msg, MFT_ERR_ARG, "opts->max_halvings = %d: must lie in 0..60 (0 = default 24)", o->max_halvings);
    if (o->grow_after < 0 || o->grow_after > 1000000) return mft__fail(msg, MFT_ERR_ARG, "opts->grow_after = %d: must lie in 0..1e6 (0 = default 3)", o->grow_after);
    if (o->no_impact != 0 && o->no_impact != 1) return mft__fail(msg, MFT_ERR_ARG, "opts->no_impact = %d: must be 0 or 1", o->no_impact);
    if (o->jacobian != 0 && o->jacobian != 1) return mft__fail(msg, MFT_ERR_ARG, "opts->jacobian = %d: must be 0 or 1", o->jacobian);
    if (!mft__in(o->dq_max, 0.0, 1e6)) return mft__fail(msg, MFT_ERR_ARG, "opts->dq_max must be finite, in [0, 1e6] (0 = default 0.2)");
    if (!mft__in(o->rho_inf, 0.0, 1.0)) return mft__fail(msg, MFT_ERR_ARG, "opts->rho_inf must lie in [0, 1]");
    if (!mft__in(o->mu, 0.0, 1e6)) return mft__fail(msg, MFT_ERR_ARG, "opts->mu must be finite, in [0, 1e6] (0 = MFT_DYN_MU_DEFAULT)");
    for (i = 0; i < MFT_MAX_MODULES; ++i) {
        if (!mft__in(o->c_helic[i], 0.0, 1e12)) return mft__fail(msg, MFT_ERR_ARG, "opts->c_helic[%d] must be finite, in [0, 1e12]", i);
        if (!mft__in(o->c_circ[i], 0.0, 1e12)) return mft__fail(msg, MFT_ERR_ARG, "opts->c_circ[%d] must be finite, in [0, 1e12]", i);
    }
    if (o->max_steps < 0) return mft__fail(msg, MFT_ERR_ARG, "opts->max_steps = %d: must be >= 0 (0 = default 1000000)", o->max_steps);
    if ((st = mft__load_check(&o->load_end, "opts->load_end.", msg)) != MFT_OK) return st;
    if ((st = mft__load_check(&o->load_start, "opts->load_start.", msg)) != MFT_OK) return st;
    if (o->load_start.control != MFT_CONTROL_FORCE && o->load_start.control != o->load_end.control)
        return mft__fail(msg, MFT_ERR_CONTROL, "opts->load_start.control differs from opts->load_end.control");
    if (o->newton.max_iter == 0) o->newton.max_iter = 20; /* the integrator's own default */
    if ((st = mft__newton_resolve(&o->newton, "opts->newton.", msg)) != MFT_OK) return st;
    if (o->t_end == 0.0) o->t_end = 1.0;
    if (o->n_out == 0) o->n_out = 100;
    if (o->max_halvings == 0) o->max_halvings = 24;
    if (o->grow_after == 0) o->grow_after = 3;
    if (o->dq_max == 0.0) o->dq_max = 0.2;
    if (o->mu == 0.0) o->mu = MFT_DYN_MU_DEFAULT;
    if (o->max_steps == 0) o->max_steps = 1000000;
    if (o->t_out) o->t_end = o->t_out[o->n_t_out - 1];
    nout = o->t_out ? o->n_t_out : o->n_out;
    if (derive && o->h_max == 0.0) {
        double hm = HUGE_VAL;
        for (i = 0; i < nout; ++i) {
            double t1 = o->t_out ? o->t_out[i] : o->t_end * (i + 1) / nout,
                   t0 = i ? (o->t_out ? o->t_out[i - 1] : o->t_end * i / nout) : 0.0;
            if (t1 - t0 < hm) hm = t1 - t0;
        }
        o->h_max = hm;
    }
    if (derive && !(o->h_max > 0.0 && o->t_end + o->h_max > o->t_end))
        return mft__fail(msg, MFT_ERR_ARG, "opts->h_max = %.3g is below the round-off of t_end = %.3g", o->h_max, o->t_end);
    return MFT_OK;
}

MFT__DEF mft_result mft_dyn_opts_resolve(const mft_dyn_opts *in, mft_dyn_opts *out, char *msg)
{
    mft_dyn_opts o;
    int st;
    if (msg) msg[0] = 0;
    if (!out) return mft__fail(msg, MFT_ERR_ARG, "mft_dyn_opts_resolve: out is NULL");
    if (in) o = *in; else memset(&o, 0, sizeof o);
    if ((st = mft__dyn_resolve(&o, 1, msg)) != MFT_OK) return (mft_result)st;
    *out = o;
    return MFT_OK;
}

MFT__DEF mft_dyn_opts mft_dyn_opts_default(void)
{
    mft_dyn_opts o;
    memset(&o, 0, sizeof o);
    (void)mft__dyn_resolve(&o, 0, NULL); /* h_max stays 0: derived from t_end, n_out */
    return o;
}

static void mft__hist_layout_dyn(const mft_model *M, int control, mft__hist_layout *L)
{
    int nx = mft_model_nx(M, control);
    memset(L, 0, sizeof *L);
    L->who = "mft_dyn_history";
    L->rec_size = sizeof(mft_dyn_record);
    L->narr = 3;
    L->off[0] = offsetof(mft_dyn_record, x);
    L->off[1] = offsetof(mft_dyn_record, v);
    L->off[2] = offsetof(mft_dyn_record, nodes);
    L->len[0] = nx > 0 ? (size_t)nx : 0;
    L->len[1] = nx > 0 ? (size_t)M->nq : 0;
    L->len[2] = nx > 0 ? (size_t)M->N * MFT_NODES * 2 : 0;
}

MFT__DEF size_t mft_dyn_history_size(const mft_model *M, int control, int cap)
{
    mft__hist_layout L;
    if (mft_model_nx(M, control) < 0 || cap < 1) return 0; /* NULL model, bad control or cap */
    mft__hist_layout_dyn(M, control, &L);
    return mft__hist_bytes(&L, cap);
}

MFT__DEF mft_result mft_dyn_history_init(mft_dyn_history *h, const mft_model *M, int control, int cap, void *buf,
                                         size_t bytes)
{
    mft__hist_layout L;
    void *recs = NULL;
    mft_result st;
    if (!h) return MFT_ERR_ARG;
    memset(h, 0, sizeof *h);
    mft__hist_layout_dyn(M, control, &L);
    if ((st = mft__hist_check(&L, M, control, cap, h->msg)) != MFT_OK) return st;
    if ((st = mft__hist_carve(&L, cap, buf, bytes, h->msg, &recs)) != MFT_OK) return st;
    h->rec = (mft_dyn_record *)recs;
    h->cap = cap; h->nx = mft_model_nx(M, control); h->nq = M->nq; h->N = M->N; h->failed_t = -1.0;
    return MFT_OK;
}

MFT__DEF mft_result mft_dyn_history_alloc(mft_dyn_history *h, const mft_model *M, int control, int cap)
{
    mft__hist_layout L;
    mft_result st;
    void *mem;
    if (!h) return MFT_ERR_ARG;
    memset(h, 0, sizeof *h);
    mft__hist_layout_dyn(M, control, &L);
    mem = mft__hist_mem(&L, M, control, cap, h->msg, &st);
    if (st == MFT_OK) st = mft_dyn_history_init(h, M, control, cap, mem, mft__hist_bytes(&L, cap));
    return mft__hist_own(st, M ? M->alloc_ctx : NULL, mem, &h->owned, &h->alloc_ctx);
}

MFT__DEF void mft_dyn_history_free(mft_dyn_history *h)
{
    if (h && h->owned) MFT_FREE(h->owned, h->alloc_ctx);
    if (h) memset(h, 0, sizeof *h);
}

/* Integrator state. */
typedef struct mft__dyn {
    const mft_model    *M;
    const mft_dyn_opts *o;
    mft_newton_opts     nw;
    int                 nx, nq, control;
    double              am, af, gam, bet, mu, t_end;
    double              floor;  /* round-off level of the inertia rows            */
    int                 fdjac;  /* 1: exact (analytic) inertia Jacobian           */
    double             *xp;
    mft__nws            w;
    mft__jet           *jets;
    double *Mq, *qs, *v1, *a1, *qdd1, *vn, *an, *qddn, *xn, *xt, *fd;
} mft__dyn;

static void mft__dyn_load(const mft__dyn *D, double t, mft_load *ld)
{
    if (D->o->load_fn) { memset(ld, 0, sizeof *ld); D->o->load_fn(D->o->user, t, ld); ld->control = D->control; }
    else mft__load_lerp(&D->o->load_start, &D->o->load_end, D->t_end > 0.0 ? t / D->t_end : 1.0, ld);
}

/* a, v, qdd at n+1 from q_{n+1} (Newmark relations and the alpha average). */
static void mft__dyn_kinematics(mft__dyn *D, const double *x, double h)
{
    int i;
    double bh2 = D->bet * h * h;
    for (i = 0; i < D->nq; ++i) {
        D->a1[i] = (x[i] - D->qs[i]) / bh2;
        D->v1[i] = D->vn[i] + h * (1.0 - D->gam) * D->an[i] + h * D->gam * D->a1[i];
        D->qdd1[i] = ((1.0 - D->am) * D->a1[i] + D->am * D->an[i] - D->af * D->qddn[i]) / (1.0 - D->af);
    }
}

/* q-partials of the fold damping force at fixed v1 by forward differences
 * (only when some damping coefficient is nonzero; no inertia pass). */
static void mft__dyn_damp_dq(mft__dyn *D, const double *x, double *J)
{
    int i, j, nq = D->nq, any = 0;
    double *f0 = D->fd, *f1 = D->fd + nq, *xp = D->xp;
    for (i = 0; i < D->M->N; ++i) any |= D->o->c_helic[i] != 0.0 || (i + 1 < D->M->N && D->o->c_circ[i] != 0.0);
    if (!any) return;
    memcpy(xp, x, sizeof(double) * (size_t)nq);
    memset(f0, 0, sizeof(double) * (size_t)nq);
    (void)mft__dyn_damping(D->M, D->o, xp, D->v1, f0, NULL, 0, 0.0);
    for (j = 0; j < nq; ++j) {
        double dj = 1e-7 * (1.0 + fabs(x[j]));
        xp[j] = x[j] + dj;
        memset(f1, 0, sizeof(double) * (size_t)nq);
        (void)mft__dyn_damping(D->M, D->o, xp, D->v1, f1, NULL, 0, 0.0);
        xp[j] = x[j];
        for (i = 0; i < nq; ++i) J[i * D->nx + j] += (f1[i] - f0[i]) / dj;
    }
}

/* Dynamic residual at t_{n+1}: static residual + inertia + damping. */
static int mft__dyn_res(mft__dyn *D, const mft_load *ld, const double *x, double h, double *r, double *J)
{
    int st, i, j, nq = D->nq, nx = D->nx;
    mft__dynk k;
    mft__dyn_kinematics(D, x, h);
    st = mft_residual(D->M, ld, x, r, J);
    if (st != MFT_OK) return st;
    memset(&k, 0, sizeof k);
    k.mu = D->mu; k.v = D->v1; k.acc = D->qdd1; k.f = r;
    if (J) { memset(D->Mq, 0, sizeof(double) * (size_t)nq * (size_t)nq); k.Mq = D->Mq; }
    mft__dyn_kin(D->M, x, &k, &D->jets[0], &D->jets[1]);
    (void)mft__dyn_damping(D->M, D->o, x, D->v1, r, NULL, nx, 0.0);
    if (J) {
        double cb = (1.0 - D->am) / ((1.0 - D->af) * D->bet * h * h);
        /* M qdd carries q/(beta h^2): its rounding error is ~ eps |q| cb |M| */
        D->floor = 1e-14 * (1.0 + mft__maxabs(x, nq)) * cb * mft__maxabs(D->Mq, nq * nq);
        double kmax = 0.0, mmax = cb * mft__maxabs(D->Mq, nq * nq);
        for (i = 0; i < nq; ++i)
            for (j = 0; j < nq; ++j) if (fabs(J[i * nx + j]) > kmax) kmax = fabs(J[i * nx + j]);
        /* the velocity terms matter only where inertia does: below 1e-6 of the
         * stiffness the modified Jacobian is as good and much cheaper */
        if (D->fdjac && mmax > 1e-6 * kmax) {
            /* exact Jacobian of the inertia and damping forces: the analytic
             * inertia Jacobian (dM/dq qdd, dc/dq and dc/dv included) */
            double gv = D->gam / (D->bet * h);
            mft__inertia_jac(D->M, x, D->v1, D->qdd1, D->mu, cb, gv, 1, J, nx, D->jets);
            (void)mft__dyn_damping(D->M, D->o, x, D->v1, NULL, J, nx, gv);
            mft__dyn_damp_dq(D, x, J);
        } else {
            for (i = 0; i < nq; ++i)
                for (j = 0; j < nq; ++j) J[i * nx + j] += cb * D->Mq[i * nq + j];
            (void)mft__dyn_damping(D->M, D->o, x, D->v1, NULL, J, nx, D->gam / (D->bet * h));
        }
    }
    for (i = 0; i < nx; ++i) if (!mft__finite(r[i])) return MFT_ERR_NONFINITE;
    return MFT_OK;
}

/* Newton on the step (Jacobian: static Jacobian + beta' M + gamma' C_damp; the
 * q-derivatives of M and c are left out: modified Newton, the exact residual
 * decides convergence). Backtracking on |r|^2. */
static int mft__dyn_newton(mft__dyn *D, const mft_load *ld, double *x, double h, int *iters)
{
    mft__nws *w = &D->w;
    int nx = D->nx, nq = D->nq, it, i, st, nfull = 0;
    double res, step = HUGE_VAL, res4 = HUGE_VAL;
    st = mft__dyn_res(D, ld, x, h, w->r, w->J);
    if (st != MFT_OK) return st;
    res = mft__maxabs(w->r, nx);
    for (it = 0; it < D->nw.max_iter; ++it) {
        double f0 = mft__norm2sq(w->r, nx), alpha = 1.0, f1 = f0, tol;
        tol = D->nw.tol_res > D->floor ? D->nw.tol_res : D->floor;
        if (res < tol && step < D->nw.tol_step) return MFT_OK;
        ++*iters;
        memcpy(w->A, w->J, sizeof(double) * (size_t)nx * (size_t)nx);
        st = mft__linsolve(D->nw.solver, nx, w->A, w->r, w->dx, w, D->nw.lm);
        if (st != MFT_OK) return st;
        step = mft__maxabs(w->dx, nq) / (1.0 + mft__maxabs(x, nq));
        if (res < tol && step < D->nw.tol_step) return MFT_OK; /* the next step would be noise */
        for (;;) {
            for (i = 0; i < nx; ++i) w->xt[i] = x[i] + alpha * w->dx[i];
            st = mft__dyn_res(D, ld, w->xt, h, w->rt, NULL);
            if (st == MFT_OK) {
                f1 = mft__norm2sq(w->rt, nx);
                if (f1 <= (1.0 - 1e-4 * alpha) * f0 || alpha < 0.02) break;
            }
            alpha *= 0.5;
            if (alpha < 0.01) break;
        }
        if (st == MFT_OK && alpha < 0.02 && f1 > 0.999 * f0 && nfull < 4) {
            /* no descent on |r|^2 near a kink of the semismooth system (the
             * min() of a connector gap, a contact switching): take the full
             * Newton step a few times (non-monotone watchdog) */
            ++nfull;
            alpha = 1.0;
            for (i = 0; i < nx; ++i) w->xt[i] = x[i] + w->dx[i];
            st = mft__dyn_res(D, ld, w->xt, h, w->rt, NULL);
            f1 = 0.0;
        }
        if (st != MFT_OK) return st;
        if (alpha < 0.02 && f1 > 0.999 * f0) return MFT_ERR_NOT_CONVERGED; /* stalled */
        memcpy(x, w->xt, sizeof(double) * (size_t)nx);
        step *= alpha;
        st = mft__dyn_res(D, ld, x, h, w->r, w->J);
        if (st != MFT_OK) return st;
        res = mft__maxabs(w->r, nx);
        if (it == 3) res4 = res;
        if (it >= 7 && res > 0.1 * res4) return MFT_ERR_NOT_CONVERGED; /* not converging: halve */
    }
    if (res < (D->nw.tol_res > D->floor ? D->nw.tol_res : D->floor) && step < D->nw.tol_step) return MFT_OK;
    return MFT_ERR_NOT_CONVERGED;
}

/* Solve the KKT system in w->A (n2), rhs -w->rt, into w->dx. The rows of
 * degenerate contacts (q = 0: every fold closed, LICQ fails) can make it
 * singular: then the regularised least-squares solution (Gauss-Newton,
 * Levenberg-Marquardt 1e-12) is used, which picks the minimum-norm multipliers. */
static int mft__dyn_kkt_solve(mft__dyn *D, int n2)
{
    mft__nws *w = &D->w;
    int st;
    memcpy(w->N2, w->A, sizeof(double) * (size_t)n2 * (size_t)n2); /* N2 is free here: keep a copy */
    st = mft__linsolve(MFT_SOLVER_LU, n2, w->A, w->rt, w->dx, w, 0.0);
    if (st == MFT_OK) return MFT_OK;
    memcpy(w->A, w->N2, sizeof(double) * (size_t)n2 * (size_t)n2);
    return mft__linsolve(MFT_SOLVER_GN_CHOLESKY, n2, w->A, w->rt, w->dx, w, 1e-12);
}

/* Consistent initial acceleration: [M A^T; A 0][qdd; dmu] = [-(r_q + c + f_d); -curv],
 * A = the g_C, g_F rows, the active contacts and the end-displacement row. */
static int mft__dyn_init_acc(mft__dyn *D, const mft_load *ld, const double *x, const double *v, double *qdd)
{
    const mft_model *M = D->M;
    mft__nws *w = &D->w;
    mft__dynk k;
    int nx = D->nx, nq = nx > 0 ? D->nq : 0, rows[8 * MFT_MAX_MODULES], na = 0, n2, i, j, st;
    double curv[8 * MFT_MAX_MODULES];
    st = mft_residual(M, ld, x, w->r, w->J);
    if (st != MFT_OK) return st;
    memset(&k, 0, sizeof k);
    memset(D->Mq, 0, sizeof(double) * (size_t)nq * (size_t)nq);
    k.mu = D->mu; k.v = v; k.f = w->r; k.Mq = D->Mq;
    mft__dyn_kin(M, x, &k, &D->jets[0], &D->jets[1]);
    (void)mft__dyn_damping(M, D->o, x, v, w->r, NULL, nx, 0.0);
    for (i = 0; i < nx - nq; ++i) {
        int row = nq + i;
        double c = 0.0;
        mft__sc s;
        if (i < M->nmu) {
            mft__module_g(M, x, i / 2, i % 2, &s);
        } else if (i < M->nmu + M->nlam) {
            int kc = i - M->nmu;
            if (mft__contact_off(M, kc)) continue;
            mft__contact_gap(M, x, kc, &s);
            if (!mft__contact_active(s.v, x[row])) continue;
            for (j = 0; j < s.n; ++j) s.g[j] = -s.g[j];
            { int a, b; for (a = 0; a < s.n; ++a) for (b = 0; b < s.n; ++b) s.h[a][b] = -s.h[a][b]; }
        } else {
            s.n = 0; /* end-displacement row: curvature left out */
        }
        {
            int a, b;
            for (a = 0; a < s.n; ++a)
                for (b = 0; b < s.n; ++b) c += s.h[a][b] * v[s.idx[a]] * v[s.idx[b]];
        }
        rows[na] = row; curv[na] = c; ++na;
    }
    n2 = nq + na;
    memset(w->A, 0, sizeof(double) * (size_t)n2 * (size_t)n2);
    for (i = 0; i < nq; ++i) {
        for (j = 0; j < nq; ++j) w->A[i * n2 + j] = D->Mq[i * nq + j];
        for (j = 0; j < na; ++j) w->A[i * n2 + nq + j] = w->A[(nq + j) * n2 + i] = w->J[i * nx + rows[j]];
        w->rt[i] = w->r[i];
    }
    for (j = 0; j < na; ++j) w->rt[nq + j] = curv[j];
    st = mft__dyn_kkt_solve(D, n2);
    if (st != MFT_OK) return st;
    memcpy(qdd, w->dx, sizeof(double) * (size_t)nq);
    return MFT_OK;
}

/* Active contacts at x (1/0 per contact, off contacts 0). Returns the count. */
static int mft__dyn_active(const mft_model *M, const double *x, unsigned char *act)
{
    int k, n = 0;
    for (k = 0; k < M->nlam; ++k) {
        mft__sc s;
        act[k] = 0;
        if (mft__contact_off(M, k)) continue;
        mft__contact_gap(M, x, k, &s);
        act[k] = (unsigned char)mft__contact_active(s.v, x[M->nq + M->nmu + k]);
        n += act[k];
    }
    return n;
}

/* Inelastic impact (a contact closed during the step): v <- the M-orthogonal
 * projection of v on the velocities allowed by g_C, g_F, the end row and the
 * active contacts, [M A^T; A 0][v'; nu] = [M v; 0]. */
static int mft__dyn_impact(mft__dyn *D, const mft_load *ld, const double *x, double *v)
{
    const mft_model *M = D->M;
    mft__nws *w = &D->w;
    int nx = D->nx, nq = D->nq, rows[8 * MFT_MAX_MODULES], na = 0, n2, i, j, st;
    unsigned char act[4 * MFT_MAX_MODULES];
    st = mft_residual(M, ld, x, w->r, w->J);
    if (st != MFT_OK) return st;
    st = mft_mass_matrix(M, x, D->mu, D->Mq, NULL, D->jets); /* dM NULL: only the two jets are used */
    if (st != MFT_OK) return st;
    (void)mft__dyn_active(M, x, act);
    for (i = 0; i < nx - nq; ++i) {
        if (i >= M->nmu && i < M->nmu + M->nlam && !act[i - M->nmu]) continue;
        rows[na++] = nq + i;
    }
    n2 = nq + na;
    memset(w->A, 0, sizeof(double) * (size_t)n2 * (size_t)n2);
    for (i = 0; i < nq; ++i) {
        double s = 0.0;
        for (j = 0; j < nq; ++j) { w->A[i * n2 + j] = D->Mq[i * nq + j]; s += D->Mq[i * nq + j] * v[j]; }
        for (j = 0; j < na; ++j) w->A[i * n2 + nq + j] = w->A[(nq + j) * n2 + i] = w->J[i * nx + rows[j]];
        w->rt[i] = -s;
    }
    for (j = 0; j < na; ++j) w->rt[nq + j] = 0.0;
    st = mft__dyn_kkt_solve(D, n2);
    if (st != MFT_OK) return st;
    memcpy(v, w->dx, sizeof(double) * (size_t)nq);
    return MFT_OK;
}

static void mft__dyn_work_vec(const mft__dyn *D, const mft_load *ld, const double *x, double F[3], double P[3])
{
    mft_end e;
    mft_end_outputs(D->M, x, &e);
    P[0] = e.uz; P[1] = e.us; P[2] = e.theta;
    F[0] = ld->control == MFT_CONTROL_DISP ? -x[D->nx - 1] : ld->Fz;
    F[1] = ld->Fs; F[2] = ld->M;
}

/* 1/2 v^T M v on the integrator's own jets (no allocation) */
static double mft__dyn_T(mft__dyn *D, const double *x, const double *v)
{
    mft__dynk k;
    memset(&k, 0, sizeof k);
    k.mu = D->mu;
    k.v = v;
    mft__dyn_kin(D->M, x, &k, &D->jets[0], &D->jets[1]);
    return k.T;
}

static void mft__dyn_store(mft__dyn *D, const mft_load *ld, const double *x, const double *v, double t,
                           double work, double diss, mft_dyn_record *rec)
{
    rec->t = t;
    rec->load = *ld;
    memcpy(rec->x, x, sizeof(double) * (size_t)D->nx);
    memcpy(rec->v, v, sizeof(double) * (size_t)D->nq);
    mft_energies_eval(D->M, ld, x, &rec->e);
    rec->kinetic = mft__dyn_T(D, x, v);
    rec->work = work;
    rec->dissipated = diss;
    rec->balance = rec->kinetic + rec->e.helical + rec->e.connector - work + diss;
    mft_end_outputs(D->M, x, &rec->end);
    rec->end.reaction = ld->control == MFT_CONTROL_DISP ? -x[D->nx - 1] : ld->Fz;
    mft_global_nodes(D->M, x, rec->nodes);
}

MFT__DEF size_t mft_dynamic_workspace_size(const mft_model *M, int control)
{
    int nx = mft_model_nx(M, control);
    size_t nq;
    if (nx < 0) return 0;
    nq = (size_t)M->nq;
    /* the Newton workspace (16-byte aligned end), two jets, then doubles */
    return mft__align16(mft_newton_workspace_size(nx)) + mft_inertia_workspace_size(M) +
           sizeof(double) * (nq * nq + 12 * nq + 3 * (size_t)nx);
}

MFT__DEF mft_result mft_dynamic(const mft_model *M, const mft_dyn_opts *opts, mft_dyn_history *h, void *ws)
{
    mft_dyn_opts o;
    mft__dyn D;
    mft_load ld;
    mft_solve_info inf;
    void *mem;
    size_t nws;
    double *x, rho, hmax, hcur, hfloor, t = 0.0, work = 0.0, diss = 0.0, Fn[3], Pn[3], pwn;
    int nx, nq, nout, kout, i, st = MFT_OK, succ = 0;
    int steps = 0, iters = 0, halv = 0, impacts = 0, bigtry = 0;
    unsigned char act0[4 * MFT_MAX_MODULES], act1[4 * MFT_MAX_MODULES];
    double hmin_seen;
    long attempts = 0;
    if (!h) return MFT_ERR_ARG;
    h->msg[0] = 0;
    if (!M || !h->rec) return (mft_result)(h->status = mft__fail(h->msg, MFT_ERR_ARG, "mft_dynamic: %s", !M ? "model is NULL" : "history not initialised (mft_dyn_history_alloc)"));
    if (opts) o = *opts; else memset(&o, 0, sizeof o);
    if ((st = mft__dyn_resolve(&o, 1, h->msg)) != MFT_OK) return (mft_result)(h->status = st);
    rho = o.rho_inf;
    nout = o.t_out ? o.n_t_out : o.n_out;
    hmax = o.h_max;
    memset(&D, 0, sizeof D);
    D.M = M; D.o = &o;
    D.control = o.load_end.control;
    D.nw = o.newton;
    nx = mft_model_nx(M, D.control);
    nq = M->nq;
    if (nx != h->nx)
        return (mft_result)(h->status = mft__fail(h->msg, MFT_ERR_CONTROL, "mft_dynamic: history holds %d unknowns, opts->load_end.control = %d needs %d (allocate it with the same control)", h->nx, D.control, nx));
    D.nx = nx; D.nq = nq; D.mu = mft__dyn_mu(o.mu); D.t_end = o.t_end;
    D.am = (2.0 * rho - 1.0) / (rho + 1.0);
    D.af = rho / (rho + 1.0);
    D.gam = 0.5 + D.af - D.am;
    D.bet = 0.25 * (D.gam + 0.5) * (D.gam + 0.5);
    h->count = 0; h->status = MFT_OK; h->failed_t = -1.0; h->total_steps = h->total_iterations = 0;
    h->ref_status = MFT_OK;
    nws = mft__align16(mft_newton_workspace_size(nx)); /* keep what follows 16-byte aligned */
    mem = mft__ws_begin(ws, mft_dynamic_workspace_size(M, D.control), M->alloc_ctx);
    if (!mem) return (mft_result)(h->status = mft__fail(h->msg, MFT_ERR_NOMEM, "mft_dynamic: workspace allocation failed"));
    mft__nws_layout(&D.w, mem, nx);
    D.jets = (mft__jet *)(void *)((char *)mem + nws);
    D.Mq = (double *)(void *)((char *)D.jets + mft_inertia_workspace_size(M));
    D.qs = D.Mq + (size_t)nq * nq; D.v1 = D.qs + nq; D.a1 = D.v1 + nq; D.qdd1 = D.a1 + nq;
    D.vn = D.qdd1 + nq; D.an = D.vn + nq; D.qddn = D.an + nq; D.fd = D.qddn + nq;
    D.xp = D.fd + 2 * nq;
    x = D.xp + nq; D.xn = x + nx; D.xt = D.xn + nx;
    D.fdjac = o.jacobian == 0;
    /* initial state */
    if (o.x0) { memcpy(x, o.x0, sizeof(double) * (size_t)nx); st = MFT_OK; }
    else {
        st = mft__reference_ws(M, D.control, x, &inf, mem); /* the Newton block of mem */
        h->ref_status = st;
        /* the reference relaxation can stall at the contact kinks of the
         * all-closed state (q ~ 0); its iterate is then within a few 1e-4 N of
         * equilibrium and the first time steps, regularised by the inertia,
         * settle it. hist->ref_status reports it. */
        if (st == MFT_ERR_NOT_CONVERGED && mft__maxabs(x, nq) < 1e-2) st = MFT_OK;
    }
    if (o.v0) memcpy(D.vn, o.v0, sizeof(double) * (size_t)nq);
    else memset(D.vn, 0, sizeof(double) * (size_t)nq);
    mft__dyn_load(&D, 0.0, &ld);
    if (st == MFT_OK) st = mft__dyn_init_acc(&D, &ld, x, D.vn, D.qddn);
    if (st != MFT_OK) {
        h->status = st; h->failed_t = 0.0; mft__ws_end(ws, mem, M->alloc_ctx);
        return mft__fail(h->msg, st, "initial state: %s", o.x0 ? mft_result_string(st) : inf.msg);
    }
    memcpy(D.an, D.qddn, sizeof(double) * (size_t)nq);
    (void)mft__dyn_active(M, x, act0);
    mft__dyn_store(&D, &ld, x, D.vn, 0.0, 0.0, 0.0, &h->rec[h->count++]);
    mft__dyn_work_vec(&D, &ld, x, Fn, Pn);
    pwn = mft__dyn_damping(M, &o, x, D.vn, NULL, NULL, 0, 0.0);
    hcur = hmax;
    hfloor = hmax * ldexp(1.0, -o.max_halvings);
    hmin_seen = HUGE_VAL;
    for (kout = 0; kout < nout && st == MFT_OK; ++kout) {
        double tk = o.t_out ? o.t_out[kout] : o.t_end * (kout + 1) / nout;
        while (t < tk - 1e-12 * (tk > 1.0 ? tk : 1.0)) {
            double hs = hcur, bh2, dqm = 0.0;
            int sst, clipped = 0;
            if (++attempts > o.max_steps) {
                st = h->status = mft__fail(h->msg, MFT_ERR_LIMIT, "opts->max_steps = %d time-step attempts reached at t = %.6g s", o.max_steps, t);
                h->failed_t = t; break;
            }
            if (t + hs >= tk - 1e-9 * hs) { hs = tk - t; clipped = 1; }
            mft__dyn_load(&D, t + hs, &ld);
            bh2 = D.bet * hs * hs;
            for (i = 0; i < nq; ++i) D.qs[i] = x[i] + hs * D.vn[i] + hs * hs * (0.5 - D.bet) * D.an[i];
            /* predictor a_{n+1} = a_n, multipliers kept */
            memcpy(D.xt, x, sizeof(double) * (size_t)nx);
            for (i = 0; i < nq; ++i) D.xt[i] = D.qs[i] + bh2 * D.an[i];
            sst = mft__dyn_newton(&D, &ld, D.xt, hs, &iters);
            if (sst != MFT_OK && sst != MFT_ERR_NONFINITE) { /* retry from the last state */
                memcpy(D.xt, x, sizeof(double) * (size_t)nx);
                sst = mft__dyn_newton(&D, &ld, D.xt, hs, &iters);
            }
            if (sst != MFT_OK && sst != MFT_ERR_NONFINITE) {
                /* and with the other Jacobian: near a kink of the semismooth
                 * system (a pressed connector contact whose gap switches end)
                 * the simpler modified Jacobian often gets through */
                memcpy(D.xt, x, sizeof(double) * (size_t)nx);
                D.fdjac = !D.fdjac;
                sst = mft__dyn_newton(&D, &ld, D.xt, hs, &iters);
                D.fdjac = !D.fdjac;
            }
            if (sst == MFT_OK) {
                for (i = 0; i < nq; ++i) if (fabs(D.xt[i] - x[i]) > dqm) dqm = fabs(D.xt[i] - x[i]);
                if (dqm > o.dq_max && hs > hfloor) sst = MFT_ERR_NOT_CONVERGED;
            }
            if (sst != MFT_OK) {
                succ = 0;
                ++halv;
                hcur = hs * 0.5;
                if (hcur < hfloor) {
                    /* stuck at a kink on the smallest scale: one more try with a
                     * large step (with rho_inf < 1 it lands near the state after
                     * the event) before giving up */
                    if (!bigtry) { bigtry = 1; hcur = hmax; continue; }
                    st = sst; h->status = sst; h->failed_t = t;
                    (void)mft__fail(h->msg, sst, "time step failed at t = %.6g s below h_max/2^max_halvings = %.3g s: %s", t, hfloor, mft_result_string(sst));
                    break;
                }
                continue;
            }
            if ((sst = mft__step_admissible(M, &ld, D.xt, x)) != MFT_OK) { st = h->status = mft__fail(h->msg, sst, "step from t = %g: %s", t, mft_result_string(sst)); h->failed_t = t; break; }
            /* accept */
            bigtry = 0;
            {
                double F1[3], P1[3], pw1;
                mft__dyn_kinematics(&D, D.xt, hs);
                mft__dyn_work_vec(&D, &ld, D.xt, F1, P1);
                for (i = 0; i < 3; ++i) work += 0.5 * (Fn[i] + F1[i]) * (P1[i] - Pn[i]);
                pw1 = mft__dyn_damping(M, &o, D.xt, D.v1, NULL, NULL, 0, 0.0);
                diss += 0.5 * hs * (pwn + pw1);
                memcpy(Fn, F1, sizeof F1); memcpy(Pn, P1, sizeof P1); pwn = pw1;
            }
            memcpy(x, D.xt, sizeof(double) * (size_t)nx);
            memcpy(D.vn, D.v1, sizeof(double) * (size_t)nq);
            memcpy(D.an, D.a1, sizeof(double) * (size_t)nq);
            memcpy(D.qddn, D.qdd1, sizeof(double) * (size_t)nq);
            {
                int closed = 0;
                (void)mft__dyn_active(M, x, act1);
                for (i = 0; i < M->nlam; ++i) if (act1[i] && !act0[i]) closed = 1;
                memcpy(act0, act1, sizeof act1);
                if (closed && !o.no_impact) {
                    double T0 = mft__dyn_T(&D, x, D.vn), T1;
                    int ist = mft__dyn_impact(&D, &ld, x, D.vn);
                    if (ist == MFT_ERR_NOMEM) {
                        st = h->status = mft__fail(h->msg, ist, "impact projection at t = %.6g s: out of memory", t);
                        h->failed_t = t; break;
                    }
                    if (ist == MFT_OK) ist = mft__dyn_init_acc(&D, &ld, x, D.vn, D.qdd1);
                    if (ist == MFT_OK) {
                        memcpy(D.qddn, D.qdd1, sizeof(double) * (size_t)nq);
                        memcpy(D.an, D.qdd1, sizeof(double) * (size_t)nq);
                        T1 = mft__dyn_T(&D, x, D.vn);
                        diss += T0 - T1;
                        ++impacts;
                    }
                }
            }
            t = clipped ? tk : t + hs;
            ++steps;
            if (hs < hmin_seen) hmin_seen = hs;
            if (!clipped || hs >= hcur) {
                if (++succ >= o.grow_after && hcur < hmax) { hcur *= 2.0; if (hcur > hmax) hcur = hmax; succ = 0; }
            }
        }
        if (st != MFT_OK) break;
        if (h->count >= h->cap) {
            st = h->status = mft__fail(h->msg, MFT_ERR_CAPACITY, "history cap = %d records: output %d of %d needs more", h->cap, kout + 1, nout);
            h->failed_t = t; break;
        }
        {
            mft_dyn_record *rec = &h->rec[h->count];
            mft__dyn_store(&D, &ld, x, D.vn, t, work, diss, rec);
            if (!mft__finite(rec->kinetic) || !mft__finite(rec->balance) || !mft__finite(rec->e.total)) {
                st = h->status = mft__fail(h->msg, MFT_ERR_NONFINITE, "non-finite energy at t = %.6g s", t);
                h->failed_t = t; break;
            }
            h->count++;
            rec->steps = steps; rec->iterations = iters; rec->halvings = halv; rec->h_min = hmin_seen;
            rec->impacts = impacts;
            h->total_steps += steps; h->total_iterations += iters;
            steps = iters = halv = impacts = 0; hmin_seen = HUGE_VAL;
        }
        if (o.progress) o.progress(o.user, kout + 1, nout);
    }
    mft__ws_end(ws, mem, M->alloc_ctx);
    return (mft_result)h->status;
}

MFT__DEF mft_result mft_dyn_history_write_csv(const char *path, const mft_model *M, const mft_dyn_history *h)
{
    FILE *f;
    int i;
    if (!M || !h || !path || (h->count > 0 && !h->rec)) return MFT_ERR_ARG;
    f = mft__hist_csv_open(path, "t,Fz,reaction,end_uz,end_us,end_theta,E_kinetic,E_helical,E_connector,E_contact,"
                                 "W_external,E_dissipated,E_balance,steps,iterations,halvings,h_min", M, 1);
    if (!f) return MFT_ERR_IO; /* could not open path */
    for (i = 0; i < h->count; ++i) {
        const mft_dyn_record *r = &h->rec[i];
        fprintf(f, "%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%d,%d,%d,%.6g", r->t,
                r->load.Fz, r->end.reaction, r->end.uz, r->end.us, r->end.theta, r->kinetic, r->e.helical,
                r->e.connector, r->e.contact, r->work, r->dissipated, r->balance, r->steps, r->iterations,
                r->halvings, r->h_min < HUGE_VAL ? r->h_min : 0.0);
        mft__csv_vec(f, r->x, M->nq);
        mft__csv_vec(f, r->v, M->nq);
        fputc('\n', f);
    }
    return mft__file_close(f);
}

/* 16 >>studies */
MFT__DEF double mft_law_wedge_moment(const mft_law *L, double w)
{
    /* int_0^w s f(s) ds: the integrand is cubic on each segment, so Simpson's
     * rule between breakpoints is exact */
    double a = 0.0, h = 0.0;
    int j;
    if (!mft__law_usable(L) || w != w) return 0.0 * HUGE_VAL; /* NaN: bad law or w */
    if (!(w > 0.0)) return 0.0;
    for (j = 0; j <= L->nseg - 1 && a < w; ++j) {
        double b = j + 1 < L->nseg ? L->brk[j] : w, m;
        if (b > w) b = w;
        if (b <= a) continue;
        m = 0.5 * (a + b);
        h += (b - a) / 6.0 * (a * mft_law_force(L, a) + 4.0 * m * mft_law_force(L, m) + b * mft_law_force(L, b));
        a = b;
    }
    return h;
}

MFT__DEF int mft_fold_bit_helical(const mft_model *M, int m)
{
    if (mft_model_nx(M, MFT_CONTROL_FORCE) < 0 || m < 0 || m >= M->N) return MFT_ERR_ARG;
    return 2 * (M->N - 1 - m);
}
MFT__DEF int mft_fold_bit_circular(const mft_model *M, int j)
{
    if (mft_model_nx(M, MFT_CONTROL_FORCE) < 0 || j < 0 || j >= M->N - 1) return MFT_ERR_ARG;
    return 2 * (M->N - 1 - j) - 1;
}

/* edges (2*ne ints) all in 0..n-1 */
static int mft__edges_ok(const int *edges, int ne, int n)
{
    int e;
    if (ne < 0 || (ne > 0 && !edges)) return 0;
    for (e = 0; e < 2 * ne; ++e) if (edges[e] < 0 || edges[e] >= n) return 0;
    return 1;
}

static int mft__code_bit(unsigned long long code, int nbits, int i) { return (int)((code >> (nbits - 1 - i)) & 1ULL); }

static unsigned long long mft__bits_code(const int *bits, int nb)
{
    unsigned long long c = 0;
    int i;
    for (i = 0; i < nb; ++i) c = (c << 1) | (unsigned long long)(bits[i] != 0);
    return c;
}

/* Largest open stable phase of a law; a law without one gets 1 mm (a nominal
 * opening: the relaxation then shows that the fold cannot stay open). */
static double mft__open_target(const mft_law *L)
{
    double w[MFT_LAW_MAX_SEG], t = 0.0;
    int n = mft_law_stable_phases(L, w, MFT_LAW_MAX_SEG), i;
    for (i = 0; i < n && i < MFT_LAW_MAX_SEG; ++i) if (w[i] > t) t = w[i];
    return t > 0.0 ? t : 1.0;
}

/* On the manifold g_C = g_F = 0 of a module, parametrised by alpha1 = sig*phi1:
 * g_C gives u, g_F gives alpha2 on the branch through 0. */
static int mft__module_on_manifold(const mft_model *M, double al1, double *u, double *al2)
{
    double s = sin(al1), h = sin(0.5 * al1), cm1 = -2.0 * h * h, c0;
    double dz = M->l * cm1 - M->H * s, ds = M->l * s + M->H * cm1;
    *u = -(dz * M->cb + ds * M->sb) / M->cb;
    c0 = M->cb * (1.0 - *u / M->l);
    if (c0 > 1.0 || c0 < -1.0) return 0;
    *al2 = M->beta - acos(c0);
    return 1;
}

static double mft__module_wa_at(const mft_model *M, double *q, int m, double al1)
{
    double u, al2, w[2];
    if (!mft__module_on_manifold(M, al1, &u, &al2)) return -HUGE_VAL;
    q[3 * m] = u; q[3 * m + 1] = M->sig[m] * al1; q[3 * m + 2] = M->sig[m] * al2;
    mft_module_elongations(M, q, m, w);
    if (w[0] < -1e-9) return -HUGE_VAL; /* D/E end would penetrate */
    return w[1];
}

/* Open module m so that wa = target (the smallest |alpha1| that reaches it). */
static void mft__module_open(const mft_model *M, double *q, int m, double target)
{
    double best_a = 0.0, best_w = -HUGE_VAL;
    int sg, k, found = 0;
    for (k = 1; k <= 300 && !found; ++k) {
        for (sg = -1; sg <= 1; sg += 2) {
            double a1 = sg * 0.004 * k, w1 = mft__module_wa_at(M, q, m, a1);
            if (w1 > best_w) { best_w = w1; best_a = a1; }
            if (w1 >= target) {
                double lo = sg * 0.004 * (k - 1), hi = a1;
                int it;
                for (it = 0; it < 50; ++it) {
                    double mid = 0.5 * (lo + hi);
                    if (mft__module_wa_at(M, q, m, mid) >= target) hi = mid; else lo = mid;
                }
                best_a = hi; found = 1;
                break;
            }
        }
    }
    (void)mft__module_wa_at(M, q, m, best_a);
}

/* The opened coordinates (u, phi1, phi2) of every module, each found on
 * its own by mft__module_open (they depend on the module only, not on the
 * other folds of a combination): open[3 m .. 3 m + 2]. */
static void mft__sweep_openings(const mft_model *M, double *open)
{
    int m;
    memset(open, 0, sizeof(double) * 3 * (size_t)M->N);
    for (m = 0; m < M->N; ++m) mft__module_open(M, open, m, mft__open_target(&M->helic[m]));
}

/* mft_sweep_seed with the module openings of mft__sweep_openings (open =
 * NULL: each one searched here); the same x either way. */
static mft_result mft__sweep_seed_with(const mft_model *M, unsigned long long code, double *x, const double *open)
{
    int nb, m, j, k, nx;
    if (!M || !x || mft_model_nx(M, MFT_CONTROL_FORCE) < 0) return MFT_ERR_ARG;
    nb = 2 * M->N - 1;
    if (nb < 64 && (code >> nb) != 0) return MFT_ERR_ARG; /* more bits than folds */
    if (M->kin != MFT_KIN_LITERAL) {
        /* no constraint manifold to search: the core's guess places the open
         * folds (uniform opening under FREE_ENDS) */
        int bits[2 * MFT_MAX_MODULES];
        for (k = 0; k < nb; ++k) bits[k] = (int)((code >> (nb - 1 - k)) & 1ULL);
        return mft_state_guess(M, bits, 1.0, x);
    }
    nx = mft_model_nx(M, MFT_CONTROL_FORCE);
    memset(x, 0, sizeof(double) * (size_t)nx);
    for (m = 0; m < M->N; ++m)
        if (mft__code_bit(code, nb, mft_fold_bit_helical(M, m))) {
            if (open) memcpy(x + 3 * m, open + 3 * m, 3 * sizeof(double));
            else mft__module_open(M, x, m, mft__open_target(&M->helic[m]));
        }
    for (j = 0; j + 1 < M->N; ++j) {
        double w[4], L[2], mean = 0.0, lsum = 0.0, wmin = 0.0;
        int np, p, gi = 3 * M->N + j;
        x[gi] = 0.0;
        np = mft_connector_elongations(M, x, j, w);
        L[0] = np == 1 ? M->H : M->H1; L[1] = M->H2;
        for (p = 0; p < np; ++p) {
            lsum += L[p];
            if (w[2 * p] < wmin) wmin = w[2 * p];
            if (w[2 * p + 1] < wmin) wmin = w[2 * p + 1];
        }
        /* mean elongation over the pairs: each pair varies linearly w_a -> w_b */
        mean = 0.0;
        for (p = 0; p < np; ++p) mean += 0.5 * L[p] * (w[2 * p] + w[2 * p + 1]);
        mean /= lsum;
        if (mft__code_bit(code, nb, mft_fold_bit_circular(M, j))) x[gi] = mft__open_target(&M->circ[j]) - mean;
        else x[gi] = -wmin;
    }
    for (k = 0; k < M->nlam; ++k) x[M->nq + M->nmu + k] = mft__contact_off(M, k) ? 0.0 : M->eps;
    return MFT_OK;
}

MFT__DEF mft_result mft_sweep_seed(const mft_model *M, unsigned long long code, double *x)
{
    return mft__sweep_seed_with(M, code, x, NULL);
}

/* The one place where sweep options are resolved (in NULL = defaults). */
static int mft__sweep_resolve(mft_sweep_opts *o, const mft_sweep_opts *in, const char *pre, char *msg)
{
    if (in) *o = *in; else memset(o, 0, sizeof *o);
    if (!mft__in(o->tol_merge, 0.0, 1e6)) return mft__fail(msg, MFT_ERR_ARG, "%stol_merge must be finite, in [0, 1e6] (0 = default 1e-5)", pre);
    if (!mft__in(o->perturb, 0.0, 10.0)) return mft__fail(msg, MFT_ERR_ARG, "%sperturb must be finite, in [0, 10] (0 = default 0.02)", pre);
    if (!mft__in(o->max_angle, -1e300, 1e300)) return mft__fail(msg, MFT_ERR_ARG, "%smax_angle must be finite (0 = pi/2, < 0 = keep all)", pre);
    if (o->no_perturb != 0 && o->no_perturb != 1) return mft__fail(msg, MFT_ERR_ARG, "%sno_perturb = %d: must be 0 or 1", pre, o->no_perturb);
    if (o->tol_merge == 0.0) o->tol_merge = 1e-5;
    if (o->perturb == 0.0) o->perturb = 0.02;
    if (o->max_angle == 0.0) o->max_angle = 0.5 * MFT__PI;
    /* the sweep's own relaxation defaults: max_iter 400 and 1e-7 N: a tie
     * between the end elongations of a TPC connector (its gap is their
     * minimum) leaves a residual floor of about lambda*H_p with the smoothed
     * multiplier lambda ~ eps^2/(2w), about 2e-8 at eps = 1e-4 */
    if (o->newton.max_iter == 0) o->newton.max_iter = 400;
    if (o->newton.tol_res == 0.0) o->newton.tol_res = 1e-7;
    o->newton.relax = 1;
    {
        char p2[48];
        snprintf(p2, sizeof p2, "%snewton.", pre);
        return mft__newton_resolve(&o->newton, p2, msg);
    }
}

MFT__DEF mft_result mft_sweep_opts_resolve(const mft_sweep_opts *in, mft_sweep_opts *out, char *msg)
{
    mft_sweep_opts o;
    int st;
    if (msg) msg[0] = 0;
    if (!out) return mft__fail(msg, MFT_ERR_ARG, "mft_sweep_opts_resolve: out is NULL");
    if ((st = mft__sweep_resolve(&o, in, "opts->", msg)) != MFT_OK) return (mft_result)st;
    *out = o;
    return MFT_OK;
}

MFT__DEF mft_sweep_opts mft_sweep_opts_default(void)
{
    mft_sweep_opts o;
    (void)mft__sweep_resolve(&o, NULL, "", NULL);
    return o;
}

/* The one place where ramp options are resolved (in NULL = defaults). */
static int mft__ramp_resolve(mft_ramp_opts *o, const mft_ramp_opts *in, char *msg)
{
    mft_sweep_opts sw;
    int st;
    if (in) *o = *in; else memset(o, 0, sizeof *o);
    if (!mft__in(o->fmax, 0.0, 1e12)) return mft__fail(msg, MFT_ERR_ARG, "opts->fmax must be finite, in [0, 1e12] N (0 = default 3)");
    if (!mft__in(o->umax, 0.0, 1e12)) return mft__fail(msg, MFT_ERR_ARG, "opts->umax must be finite, in [0, 1e12] mm (0 = default 8)");
    if (o->nsteps < 0 || o->nsteps > 10000000) return mft__fail(msg, MFT_ERR_ARG, "opts->nsteps = %d: must lie in 0..1e7 (0 = default 60)", o->nsteps);
    if (o->nbisect < 0 || o->nbisect > 60) return mft__fail(msg, MFT_ERR_ARG, "opts->nbisect = %d: must lie in 0..60 (0 = default 6)", o->nbisect);
    if (o->ramps < 0 || o->ramps > 15) return mft__fail(msg, MFT_ERR_ARG, "opts->ramps = %d: a mask of (1 << MFT_RAMP_*), 0..15 (0 = all four)", o->ramps);
    if ((st = mft__sweep_resolve(&sw, &o->sweep, "opts->sweep.", msg)) != MFT_OK) return st;
    o->sweep = sw;
    if (o->fmax == 0.0) o->fmax = 3.0;
    if (o->umax == 0.0) o->umax = 8.0;
    if (o->nsteps == 0) o->nsteps = 60;
    if (o->nbisect == 0) o->nbisect = 6;
    if (o->ramps == 0) o->ramps = 15;
    return MFT_OK;
}

MFT__DEF mft_result mft_ramp_opts_resolve(const mft_ramp_opts *in, mft_ramp_opts *out, char *msg)
{
    mft_ramp_opts o;
    int st;
    if (msg) msg[0] = 0;
    if (!out) return mft__fail(msg, MFT_ERR_ARG, "mft_ramp_opts_resolve: out is NULL");
    if ((st = mft__ramp_resolve(&o, in, msg)) != MFT_OK) return (mft_result)st;
    *out = o;
    return MFT_OK;
}

MFT__DEF mft_ramp_opts mft_ramp_opts_default(void)
{
    mft_ramp_opts o;
    (void)mft__ramp_resolve(&o, NULL, NULL);
    return o;
}

/* Rotations enter only through sin, cos and tan: phi and phi + 2 pi are the
 * same configuration. Bring every phi into (-pi, pi]. */
static void mft__wrap_angles(const mft_model *M, double *x)
{
    int m, e;
    for (m = 0; m < M->N; ++m)
        for (e = 1; e <= 2; ++e) {
            double *p = &x[3 * m + e];
            /* fmod first: a repeated -2 pi does not move a large angle (1e300) */
            if (*p > MFT__PI || *p <= -MFT__PI) *p = fmod(*p, 2.0 * MFT__PI);
            if (*p > MFT__PI) *p -= 2.0 * MFT__PI;
            else if (*p <= -MFT__PI) *p += 2.0 * MFT__PI;
        }
}

/* mft_relax_stable with the Newton and stability workspace (work: NULL or
 * mft__solve_ws_size(nx) bytes). */
static mft_result mft__relax_stable_ws(const mft_model *M, const mft_load *load, double *x, const mft_sweep_opts *opts,
                                       int *stable, mft_stability_info *si, int *rescued, void *work);

MFT__DEF mft_result mft_relax_stable(const mft_model *M, const mft_load *load, double *x, const mft_sweep_opts *opts,
                                     int *stable, mft_stability_info *si, int *rescued)
{
    return mft__relax_stable_ws(M, load, x, opts, stable, si, rescued, NULL);
}

static mft_result mft__relax_stable_ws(const mft_model *M, const mft_load *load, double *x, const mft_sweep_opts *opts,
                                       int *stable, mft_stability_info *si, int *rescued, void *work)
{
    mft_sweep_opts o;
    mft_solve_info inf;
    mft_stability_info sdummy;
    double dir[4 * MFT_MAX_MODULES], xt[MFT_STATE_MAX_X + 1];
    mft__ptc ps;
    int st, nx, sg, i;
    if (!M || !x || mft_model_nx(M, MFT_CONTROL_FORCE) < 0) return MFT_ERR_ARG;
    if (!si) si = &sdummy;
    if (rescued) *rescued = 0;
    if (stable) *stable = 0;
    if ((st = mft__sweep_resolve(&o, opts, "opts->", NULL)) != MFT_OK) return (mft_result)st;
    if ((st = mft__load_check(load, "load->", NULL)) != MFT_OK) return (mft_result)st;
    nx = mft_model_nx(M, load ? load->control : MFT_CONTROL_FORCE);
    memcpy(xt, x, sizeof(double) * (size_t)nx);
    ps.it = 0;
    st = mft__newton_ps(M, load, x, &o.newton, &inf, work, &ps, 0);
    if (st == MFT_ERR_NOMEM) return (mft_result)st; /* reported, not masked by the retry */
    {
        int it1 = inf.iterations;
        if (st != MFT_OK && st != MFT_ERR_NONFINITE) {
            /* the pseudo-transient run can cycle; retry from the start with
             * Newton + line search and the core's own relaxation fallback,
             * which goes on with the first relaxation (ps) where it stopped:
             * the iterates of a relaxation from the start with 4 x the budget */
            mft_newton_opts o2 = o.newton;
            o2.relax = 0;
            o2.no_fallback = 0;
            memcpy(x, xt, sizeof(double) * (size_t)nx);
            st = mft__newton_ps(M, load, x, &o2, &inf, work, &ps, 0);
            it1 += inf.iterations;
        }
        MFT_RELAX_TRACE("stable", st, it1);
        (void)it1;
    }
    if (st != MFT_OK) return (mft_result)st;
    mft__wrap_angles(M, x);
    st = mft_stability(M, load, x, si, dir, work);
    if (st != MFT_OK) return (mft_result)st;
    if (si->stable || o.no_perturb || !(mft__maxabs(dir, M->nq) > 0.0)) {
        if (stable) *stable = si->stable;
        return MFT_OK;
    }
    {
        double dm = mft__maxabs(dir, M->nq);
        for (sg = -1; sg <= 1; sg += 2) {
            mft_stability_info s2;
            memcpy(xt, x, sizeof(double) * (size_t)nx);
            for (i = 0; i < M->nq; ++i) xt[i] += sg * o.perturb * dir[i] / dm;
            st = mft_newton(M, load, xt, &o.newton, &inf, work);
            MFT_RELAX_TRACE("perturb", st, inf.iterations);
            if (st == MFT_ERR_NOMEM) return (mft_result)st;
            if (st != MFT_OK) continue;
            mft__wrap_angles(M, xt);
            st = mft_stability(M, load, xt, &s2, NULL, work);
            if (st == MFT_ERR_NOMEM) return (mft_result)st;
            if (st != MFT_OK || !s2.stable) continue;
            memcpy(x, xt, sizeof(double) * (size_t)nx);
            *si = s2;
            if (rescued) *rescued = 1;
            if (stable) *stable = 1;
            return MFT_OK;
        }
    }
    return MFT_OK; /* a saddle: *stable stays 0 */
}

/* mft_relax_stable folded into one int for the ramps: MFT_OK stable, 1 saddle,
 * or the negative code. */
static int mft__relax_code(const mft_model *M, const mft_load *load, double *x, const mft_sweep_opts *o)
{
    int stab = 0, rc = mft_relax_stable(M, load, x, o, &stab, NULL, NULL);
    return rc < 0 ? rc : (stab ? MFT_OK : 1);
}

static double mft__qdist(const double *a, const double *b, int n)
{
    double d = 0.0;
    int i;
    for (i = 0; i < n; ++i) if (fabs(a[i] - b[i]) > d) d = fabs(a[i] - b[i]);
    return d;
}

static void mft__state_fill(const mft_model *M, const double *x, const mft_stability_info *si, mft_state *s)
{
    mft_energies e;
    memset(s, 0, sizeof *s);
    s->nx = mft_model_nx(M, MFT_CONTROL_FORCE);
    memcpy(s->x, x, sizeof(double) * (size_t)s->nx);
    s->nbits = mft_fold_states(M, x, s->bits);
    s->code = mft__bits_code(s->bits, s->nbits);
    mft_state_label(s->bits, s->nbits, s->label);
    mft_end_outputs(M, x, &s->end);
    mft_energies_eval(M, NULL, x, &e);
    s->energy = e.helical + e.connector;
    s->min_eig = si ? si->min_eig : 0.0;
}

/* mft_sweep relaxes its combinations in batches of MFT__SWEEP_CHUNK (their
 * results wait there for the merge); built with OpenMP, up to
 * MFT_SWEEP_MAX_THREADS threads share a batch, each with its own solve
 * scratch in the sweep's workspace. */
#ifndef MFT__SWEEP_CHUNK
#define MFT__SWEEP_CHUNK 4096
#endif
#ifdef _OPENMP
#include <omp.h>
#ifndef MFT_SWEEP_MAX_THREADS
#define MFT_SWEEP_MAX_THREADS 16
#endif
#else
#undef MFT_SWEEP_MAX_THREADS
#define MFT_SWEEP_MAX_THREADS 1
#endif

/* the sweep's workspace: MFT_SWEEP_MAX_THREADS solve scratches, the batch
 * (state vector + min eigenvalue per combination, then three ints: code,
 * stable, rescued) and the state map (2^nb + 1 + n ints, n <= 2^nb) */
typedef struct mft__swl { size_t solve, batch, total; int ck, nx; } mft__swl;
static int mft__sweep_layout(const mft_model *M, mft__swl *L)
{
    int nx = mft_model_nx(M, MFT_CONTROL_FORCE), nb;
    size_t nc;
    if (nx < 0) return 0;
    nb = 2 * M->N - 1;
    if (nb > 30) return 0;
    nc = (size_t)1 << nb;
    L->nx = nx;
    L->ck = nc < MFT__SWEEP_CHUNK ? (int)nc : MFT__SWEEP_CHUNK;
    L->solve = mft__solve_ws_size(nx);
    L->batch = mft__align16(sizeof(double) * (size_t)L->ck * (size_t)(nx + 1) + sizeof(int) * 3 * (size_t)L->ck);
    L->total = L->solve * MFT_SWEEP_MAX_THREADS + L->batch + sizeof(int) * (2 * nc + 1);
    return 1;
}

MFT__DEF size_t mft_sweep_workspace_size(const mft_model *M)
{
    mft__swl L;
    return M && mft__sweep_layout(M, &L) ? L.total : 0;
}

MFT__DEF mft_result mft_sweep(const mft_model *M, const mft_sweep_opts *opts, mft_state *states, int cap,
                              int *nstates, int *combo_state, mft_sweep_info *info, void *work)
{
    mft_sweep_opts o;
    mft_sweep_info dummy;
    mft__swl lay;
    double open[3 * MFT_MAX_MODULES], *cbuf;
    char *mem;
    int nb, n = 0, i, j, nthr = 1, *crc, *cstab, *cresc;
    unsigned long long c, nc, c0;
    if (!info) info = &dummy;
    memset(info, 0, sizeof *info);
    if (nstates) *nstates = 0;
    if (!M || !states || !nstates || mft_model_nx(M, MFT_CONTROL_FORCE) < 0)
        return mft__fail(info->msg, MFT_ERR_ARG, "mft_sweep: %s", !M ? "model is NULL" : !states ? "states is NULL" : !nstates ? "nstates is NULL" : "model not initialised");
    if (cap < 1) return mft__fail(info->msg, MFT_ERR_ARG, "mft_sweep: cap = %d must be >= 1", cap);
    {
        int st = mft__sweep_resolve(&o, opts, "opts->", info->msg);
        if (st != MFT_OK) return (mft_result)st;
    }
    nb = 2 * M->N - 1;
    /* the counters of mft_sweep_info are int */
    if (nb > 30) return mft__fail(info->msg, MFT_ERR_CAPACITY, "mft_sweep: 2N-1 = %d folds, at most 30 (2^30 combinations, N <= 15)", nb);
    nc = 1ULL << nb;
    info->ncombos = (int)nc;
    (void)mft__sweep_layout(M, &lay);
    mem = (char *)mft__ws_begin(work, lay.total, M->alloc_ctx);
    if (!mem) return mft__fail(info->msg, MFT_ERR_NOMEM, "mft_sweep: workspace allocation failed");
    cbuf = (double *)(void *)(mem + lay.solve * MFT_SWEEP_MAX_THREADS);
    crc = (int *)(void *)(cbuf + (size_t)lay.ck * (size_t)(lay.nx + 1));
    cstab = crc + lay.ck;
    cresc = cstab + lay.ck;
#ifdef _OPENMP
    nthr = omp_get_max_threads();
    if (nthr > MFT_SWEEP_MAX_THREADS) nthr = MFT_SWEEP_MAX_THREADS;
    if (nthr < 1) nthr = 1;
#endif
    if (M->kin == MFT_KIN_LITERAL) mft__sweep_openings(M, open);
    /* the relaxations of a batch are independent (in parallel under
     * OpenMP), the merge into states runs after them in combination
     * order: the same states for any thread count */
    for (c0 = 0; c0 < nc; c0 += (unsigned long long)lay.ck) {
        int nck = nc - c0 < (unsigned long long)lay.ck ? (int)(nc - c0) : lay.ck, t;
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 1) num_threads(nthr)
#endif
        for (t = 0; t < nck; ++t) {
            mft_stability_info si;
            double *xc = cbuf + (size_t)t * (size_t)(lay.nx + 1);
            int slot = 0;
#ifdef _OPENMP
            slot = omp_get_thread_num();
#endif
            mft__sweep_seed_with(M, c0 + (unsigned long long)t, xc, M->kin == MFT_KIN_LITERAL ? open : NULL);
            cresc[t] = 0; cstab[t] = 0;
            crc[t] = mft__relax_stable_ws(M, NULL, xc, &o, &cstab[t], &si, &cresc[t], mem + lay.solve * (size_t)slot);
            xc[lay.nx] = si.min_eig;
        }
        (void)nthr;
        for (t = 0; t < nck; ++t) {
            mft_stability_info si;
            int rc = crc[t], stab = cstab[t], resc = cresc[t], bits[2 * MFT_MAX_MODULES], found = -1;
            unsigned long long code;
            double *x = cbuf + (size_t)t * (size_t)(lay.nx + 1);
            c = c0 + (unsigned long long)t;
            if (combo_state) combo_state[c] = -1;
            if (rc == MFT_ERR_NOMEM) {
                mft__ws_end(work, mem, M->alloc_ctx);
                return mft__fail(info->msg, rc, "mft_sweep: out of memory in the relaxation of combination %llu", c);
            }
            if (rc < 0) { info->nfailed++; continue; }
            info->nconverged++;
            if (!stab || resc) info->nsaddle++;
            if (!stab) continue;
            if (resc) info->nrescued++;
            if (o.max_angle > 0.0) {
                int bad = 0;
                for (i = 0; i < M->N; ++i)
                    if (fabs(x[3 * i + 1]) > o.max_angle || fabs(x[3 * i + 2]) > o.max_angle) bad = 1;
                if (bad) { info->ninadmissible++; continue; }
            }
            mft_fold_states(M, x, bits);
            code = mft__bits_code(bits, nb);
            for (i = 0; i < n; ++i)
                if (states[i].code == code && mft__qdist(states[i].x, x, M->nq) < o.tol_merge) { found = i; break; }
            if (found < 0) {
                if (n >= cap) {
                    mft__ws_end(work, mem, M->alloc_ctx);
                    return mft__fail(info->msg, MFT_ERR_CAPACITY, "mft_sweep: more than cap = %d stable states", cap);
                }
                memset(&si, 0, sizeof si);
                si.min_eig = x[lay.nx];
                mft__state_fill(M, x, &si, &states[n]);
                states[n].first_seed = (int)c;
                found = n++;
                *nstates = n; /* the states kept so far, also on a later failure */
            }
            states[found].seeds++;
            if (combo_state) combo_state[c] = found;
        }
    }
    /* sort by code (insertion sort), remap the combination indices through
     * first_seed (unique: each state was first reached by one combination) */
    {
        int *oldseed = NULL, *seedmap = NULL;
        mft_state tmp;
        if (combo_state) {
            oldseed = (int *)(void *)(mem + lay.solve * MFT_SWEEP_MAX_THREADS + lay.batch);
            seedmap = oldseed + n + 1;
            for (i = 0; i < n; ++i) oldseed[i] = states[i].first_seed;
        }
        for (i = 1; i < n; ++i) {
            tmp = states[i];
            for (j = i - 1; j >= 0 && states[j].code > tmp.code; --j) states[j + 1] = states[j];
            states[j + 1] = tmp;
        }
        if (combo_state) {
            for (i = 0; i < n; ++i) seedmap[states[i].first_seed] = i;
            for (c = 0; c < nc; ++c)
                if (combo_state[c] >= 0) combo_state[c] = seedmap[oldseed[combo_state[c]]];
        }
    }
    mft__ws_end(work, mem, M->alloc_ctx);
    for (i = 0; i < n; ++i) {
        states[i].twin = 0;
        for (j = 0; j < n; ++j) if (j != i && states[j].code == states[i].code) states[i].twin = 1;
    }
    for (i = 0; i < n; ++i)
        if (states[i].twin && (i == 0 || states[i - 1].code != states[i].code)) info->ntwins++;
    return MFT_OK;
}

MFT__DEF mft_result mft_label_to_bits(const char *label, int nbits, int *bits)
{
    unsigned long long c = 0;
    int nd, i, pad;
    if (!label || !bits || nbits < 1 || nbits > 63) return MFT_ERR_ARG;
    nd = (int)strlen(label);
    if (nd != (nbits + 3) / 4) return MFT_ERR_PARSE;
    for (i = 0; i < nd; ++i) {
        int ch = label[i], v;
        if (ch >= '0' && ch <= '9') v = ch - '0';
        else if (ch >= 'A' && ch <= 'F') v = ch - 'A' + 10;
        else if (ch >= 'a' && ch <= 'f') v = ch - 'a' + 10;
        else return MFT_ERR_PARSE;
        c = (c << 4) | (unsigned long long)v;
    }
    pad = 4 * nd - nbits;
    if (pad > 0 && (c >> nbits) != 0) return MFT_ERR_PARSE; /* padding must be zero */
    for (i = 0; i < nbits; ++i) bits[i] = mft__code_bit(c, nbits, i);
    return MFT_OK;
}

MFT__DEF mft_result mft_state_find(const mft_state *s, int n, const char *label, int *index)
{
    int i;
    if (index) *index = -1;
    if (!label || !index || n < 0 || (n > 0 && !s)) return MFT_ERR_ARG;
    for (i = 0; i < n; ++i)
        if (strcmp(s[i].label, label) == 0) { *index = i; return MFT_OK; }
    return MFT_ERR_NOT_FOUND;
}

MFT__DEF int mft_state_open_helical(const mft_model *M, const mft_state *s)
{
    int m, c = 0;
    if (!s || mft_model_nx(M, MFT_CONTROL_FORCE) < 0 || s->nbits != 2 * M->N - 1) return MFT_ERR_ARG;
    for (m = 0; m < M->N; ++m) c += s->bits[mft_fold_bit_helical(M, m)] != 0;
    return c;
}

static int mft__popcount(unsigned long long v)
{
    int c = 0;
    while (v) { v &= v - 1; ++c; }
    return c;
}

MFT__DEF mft_result mft_graph_hamming(const mft_state *s, int n, int *edges, int cap, int *nedges)
{
    int i, j, ne = 0;
    if (nedges) *nedges = 0;
    if (!nedges || n < 0 || cap < 0 || (n > 0 && !s) || (cap > 0 && !edges)) return MFT_ERR_ARG;
    for (i = 0; i < n; ++i)
        for (j = i + 1; j < n; ++j)
            if (mft__popcount(s[i].code ^ s[j].code) == 1) {
                if (ne >= cap) return MFT_ERR_CAPACITY;
                edges[2 * ne] = i; edges[2 * ne + 1] = j;
                *nedges = ++ne;
            }
    return MFT_OK;
}

MFT__DEF mft_result mft_graph_shortest_path(int n, const int *edges, int ne, int directed, int from, int to, int *path,
                                            int cap, int *plen, void *alloc_ctx)
{
    int *prev, *queue, head = 0, tail = 0, e, len = 0, v;
    if (plen) *plen = 0;
    if (n < 1 || from < 0 || from >= n || to < 0 || to >= n || !path || !plen || cap < 1 ||
        !mft__edges_ok(edges, ne, n))
        return MFT_ERR_ARG;
    prev = (int *)MFT_MALLOC(sizeof(int) * 2 * (size_t)n, alloc_ctx);
    if (!prev) return MFT_ERR_NOMEM;
    queue = prev + n;
    for (v = 0; v < n; ++v) prev[v] = -2;
    prev[from] = -1;
    queue[tail++] = from;
    while (head < tail && prev[to] == -2) {
        int u = queue[head++];
        for (e = 0; e < ne; ++e) {
            int a = edges[2 * e], b = edges[2 * e + 1], w = -1;
            if (a == u) w = b;
            else if (!directed && b == u) w = a;
            if (w >= 0 && w < n && prev[w] == -2) { prev[w] = u; queue[tail++] = w; }
        }
    }
    if (prev[to] != -2) {
        for (v = to; v != -1; v = prev[v]) ++len;
        if (len > cap) { MFT_FREE(prev, alloc_ctx); return MFT_ERR_CAPACITY; }
        e = len;
        for (v = to; v != -1; v = prev[v]) path[--e] = v;
    }
    MFT_FREE(prev, alloc_ctx);
    *plen = len;
    return MFT_OK;
}

static void mft__ramp_load(int ramp, double val, double uz0, mft_load *ld)
{
    memset(ld, 0, sizeof *ld);
    if (ramp >= MFT_RAMP_DISP_UP) { ld->control = MFT_CONTROL_DISP; ld->uz = uz0 + val; }
    else ld->Fz = val;
}

static int mft__same_bits(const int *a, const int *b, int n)
{
    int i;
    for (i = 0; i < n; ++i) if ((a[i] != 0) != (b[i] != 0)) return 0;
    return 1;
}

/* One ramp from state `from`; returns 1 and fills t if the fold state changed. */
static int mft__ramp_one(const mft_model *M, const mft_state *s, int n, int from, int ramp, const mft_ramp_opts *o,
                         mft_transition *t)
{
    double x[MFT_STATE_MAX_X + 1], xl[MFT_STATE_MAX_X + 1], xh[MFT_STATE_MAX_X + 1];
    double range = ramp >= MFT_RAMP_DISP_UP ? o->umax : o->fmax, sgn = (ramp % 2 == 0) ? 1.0 : -1.0;
    double dl = range / o->nsteps, lo = 0.0, hi = 0.0, uz0 = s[from].end.uz;
    int nxf = mft_model_nx(M, MFT_CONTROL_FORCE), step, bits[2 * MFT_MAX_MODULES], nb = s[from].nbits, k, changed = 0;
    mft_load ld;
    memset(x, 0, sizeof x);
    memcpy(x, s[from].x, sizeof(double) * (size_t)nxf);
    memcpy(xl, x, sizeof x);
    int unconv = 0;
    for (step = 1; step <= o->nsteps && !changed; ++step) {
        double val = sgn * dl * step;
        int rc;
        memcpy(xh, xl, sizeof x);
        mft__ramp_load(ramp, val, uz0, &ld);
        rc = mft__relax_code(M, &ld, xh, &o->sweep);
        if (rc == MFT_ERR_NOMEM) return rc;
        if (rc == MFT_ERR_NONFINITE) return 0;
        mft_fold_states(M, xh, bits);
        if (!mft__same_bits(bits, s[from].bits, nb)) { changed = 1; hi = val; unconv = rc != MFT_OK; }
        else if (rc != MFT_OK) return 0; /* lost without a change: stop here */
        else { lo = val; memcpy(xl, xh, sizeof x); }
    }
    if (!changed) return 0;
    for (k = 0; k < o->nbisect; ++k) {
        double mid = 0.5 * (lo + hi);
        int rc;
        memcpy(x, xl, sizeof x);
        mft__ramp_load(ramp, mid, uz0, &ld);
        rc = mft__relax_code(M, &ld, x, &o->sweep);
        if (rc == MFT_ERR_NOMEM) return rc;
        if (rc == MFT_ERR_NONFINITE) break;
        mft_fold_states(M, x, bits);
        if (!mft__same_bits(bits, s[from].bits, nb)) { hi = mid; memcpy(xh, x, sizeof x); unconv = rc != MFT_OK; }
        else if (rc != MFT_OK) break;
        else { lo = mid; memcpy(xl, x, sizeof x); }
    }
    memset(t, 0, sizeof *t);
    t->unconverged = unconv;
    t->from = from;
    t->ramp = ramp;
    t->load = hi;
    mft_fold_states(M, xh, bits);
    mft_state_label(bits, nb, t->label);
    for (k = 0; k < nb; ++k) t->nflip += (bits[k] != 0) != (s[from].bits[k] != 0);
    /* unload in the same steps, then release the end */
    {
        int ns = (int)ceil(fabs(hi) / dl - 1e-9), i, best = -1;
        double bd = HUGE_VAL;
        unsigned long long code;
        for (i = ns - 1; i >= 0; --i) {
            double val = hi * i / (ns > 0 ? ns : 1);
            int rc;
            mft__ramp_load(ramp, val, uz0, &ld);
            rc = mft__relax_code(M, &ld, xh, &o->sweep);
            if (rc == MFT_ERR_NOMEM) return rc;
            if (rc == MFT_ERR_NONFINITE) { t->to = -1; return 1; }
        }
        {
            int rc = mft__relax_code(M, NULL, xh, &o->sweep);
            if (rc == MFT_ERR_NOMEM) return rc;
            if (rc != MFT_OK) { t->to = -1; return 1; }
        }
        mft_fold_states(M, xh, bits);
        code = mft__bits_code(bits, nb);
        for (i = 0; i < n; ++i) {
            double d;
            if (s[i].code != code) continue;
            d = mft__qdist(s[i].x, xh, M->nq);
            if (d < bd) { bd = d; best = i; }
        }
        t->to = best;
    }
    return 1;
}

MFT__DEF mft_result mft_transitions(const mft_model *M, const mft_state *s, int n, const mft_ramp_opts *opts,
                                    mft_transition *out, int cap, int *nout)
{
    mft_ramp_opts o;
    int i, r, nt = 0, st;
    if (nout) *nout = 0;
    if (!M || !s || !nout || n < 0 || cap < 0 || (!out && cap > 0) || mft_model_nx(M, MFT_CONTROL_FORCE) < 0)
        return MFT_ERR_ARG;
    if ((st = mft__ramp_resolve(&o, opts, NULL)) != MFT_OK) return (mft_result)st;
    for (i = 0; i < n; ++i)
        if (s[i].nbits != 2 * M->N - 1 || s[i].nx != mft_model_nx(M, MFT_CONTROL_FORCE)) return MFT_ERR_ARG; /* not this model's states */
    for (i = 0; i < n; ++i)
        for (r = 0; r < 4; ++r) {
            mft_transition t;
            if (!(o.ramps & (1 << r))) continue;
            st = mft__ramp_one(M, s, n, i, r, &o, &t);
            if (st < 0) return (mft_result)st; /* out of memory */
            if (!st) continue;
            if (nt >= cap) return MFT_ERR_CAPACITY;
            out[nt++] = t;
            *nout = nt;
        }
    return MFT_OK;
}

static void mft__colour(double t, char *buf)
{
    /* diverging map: -1 blue, 0 light grey, +1 red */
    double r, g, b;
    if (!(t == t)) t = 0.0;
    if (t > 1.0) t = 1.0;
    if (t < -1.0) t = -1.0;
    if (t >= 0.0) { r = 0.93 + 0.07 * t; g = 0.93 - 0.75 * t; b = 0.93 - 0.80 * t; }
    else { r = 0.93 + 0.80 * t; g = 0.93 + 0.55 * t; b = 0.93 + 0.07 * t; }
    sprintf(buf, "#%02x%02x%02x", (int)(255 * r + 0.5), (int)(255 * g + 0.5), (int)(255 * b + 0.5));
}

static const char *mft__ramp_name(int r)
{
    static const char *nm[4] = {"F+", "F-", "u+", "u-"};
    return r >= 0 && r < 4 ? nm[r] : "?";
}

MFT__DEF mft_result mft_states_write_csv(const char *path, const mft_model *M, const mft_state *s, int n, double theta_ref,
                                         double l0)
{
    FILE *f;
    int i, k;
    if (!path || !M || (!s && n > 0)) return MFT_ERR_ARG;
    f = fopen(path, "w");
    if (!f) return MFT_ERR_IO; /* could not open path */
    fprintf(f, "index,label,bits,open_helical,seeds,twin,theta,theta_norm,uz,us,uz_l0,us_l0,energy,min_eig\n");
    for (i = 0; i < n; ++i) {
        fprintf(f, "%d,%s,", i, s[i].label);
        for (k = 0; k < s[i].nbits; ++k) fputc(s[i].bits[k] ? '1' : '0', f);
        fprintf(f, ",%d,%d,%d,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.6g\n", mft_state_open_helical(M, &s[i]), s[i].seeds,
                s[i].twin, s[i].end.theta, theta_ref != 0.0 ? s[i].end.theta / theta_ref : 0.0, s[i].end.uz,
                s[i].end.us, s[i].end.uz / l0, s[i].end.us / l0, s[i].energy, s[i].min_eig);
    }
    fclose(f);
    return MFT_OK;
}

MFT__DEF mft_result mft_graph_write_dot(const char *path, const mft_state *s, int n, const int *edges, int ne,
                                        const mft_transition *tr, int ntr, double theta_ref, const char *title)
{
    FILE *f;
    int i;
    char col[16];
    if (!path || n < 0 || (!s && n > 0) || !mft__edges_ok(edges, ne, n) || ntr < 0 || (ntr > 0 && !tr)) return MFT_ERR_ARG;
    f = fopen(path, "w");
    if (!f) return MFT_ERR_IO; /* could not open path */
    fprintf(f, "digraph mft_states {\n  label=\"%s\";\n  node [shape=circle, style=filled, fontname=\"Helvetica\"];\n",
            title ? title : "");
    for (i = 0; i < n; ++i) {
        mft__colour(theta_ref != 0.0 ? s[i].end.theta / theta_ref : 0.0, col);
        fprintf(f, "  s%d [label=\"%s\", fillcolor=\"%s\", tooltip=\"theta=%.4g uz=%.4g us=%.4g\"];\n", i, s[i].label,
                col, s[i].end.theta, s[i].end.uz, s[i].end.us);
    }
    for (i = 0; i < ne; ++i) fprintf(f, "  s%d -> s%d [dir=none, color=\"#777777\"];\n", edges[2 * i], edges[2 * i + 1]);
    for (i = 0; i < ntr; ++i) {
        if (tr[i].to < 0 || tr[i].to == tr[i].from) continue;
        fprintf(f, "  s%d -> s%d [color=\"%s\", label=\"%s %.3g%s\", constraint=false];\n", tr[i].from, tr[i].to,
                tr[i].ramp < 2 ? "#1f6fd0" : "#d07a1f", mft__ramp_name(tr[i].ramp), tr[i].load,
                tr[i].nflip > 1 ? " av" : "");
    }
    fprintf(f, "}\n");
    fclose(f);
    return MFT_OK;
}

/* Position of state i in the graph drawing: column = its number of open
 * folds, row = its rank among the earlier states of that column, columns
 * centred on the tallest (cnt: states per column, maxc: the tallest). */
static void mft__graph_pos(const mft_state *s, int i, const int *cnt, int maxc, double *x, double *y)
{
    int l = mft__popcount(s[i].code), r = 0, j;
    for (j = 0; j < i; ++j) r += mft__popcount(s[j].code) == l;
    *x = 90 + 110 * l;
    *y = 90 + 46 * (r + 0.5 * (maxc - cnt[l]));
}

MFT__DEF mft_result mft_graph_write_svg(const char *path, const mft_state *s, int n, const int *edges, int ne,
                                        const mft_transition *tr, int ntr, double theta_ref, const char *title)
{
    FILE *f;
    double ax, ay, bx, by;
    int i, e, maxl = 0, maxc = 1, cnt[70], W, Hh;
    char col[16];
    if (!path || n < 0 || (!s && n > 0) || !mft__edges_ok(edges, ne, n) || ntr < 0 || (ntr > 0 && !tr)) return MFT_ERR_ARG;
    /* layout: column = number of open folds, rows by code (no allocation:
     * each position is recomputed from the states, mft__graph_pos) */
    for (i = 0; i < 70; ++i) cnt[i] = 0;
    for (i = 0; i < n; ++i) {
        int l = mft__popcount(s[i].code);
        if (l > maxl) maxl = l;
        if (++cnt[l] > maxc) maxc = cnt[l];
    }
    W = 140 + 110 * (maxl + 1);
    Hh = 150 + 46 * maxc;
    f = fopen(path, "w");
    if (!f) return MFT_ERR_IO; /* could not open path */
    fprintf(f, "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" font-family=\"Helvetica,Arial\">\n", W, Hh);
    fprintf(f, "<defs><marker id=\"ar\" viewBox=\"0 0 10 10\" refX=\"10\" refY=\"5\" markerWidth=\"6\" markerHeight=\"6\" orient=\"auto\"><path d=\"M0,0 L10,5 L0,10 z\" fill=\"#1f6fd0\"/></marker>"
               "<marker id=\"ao\" viewBox=\"0 0 10 10\" refX=\"10\" refY=\"5\" markerWidth=\"6\" markerHeight=\"6\" orient=\"auto\"><path d=\"M0,0 L10,5 L0,10 z\" fill=\"#d07a1f\"/></marker></defs>\n");
    fprintf(f, "<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n");
    fprintf(f, "<text x=\"10\" y=\"22\" font-size=\"14\">%s</text>\n", title ? title : "");
    fprintf(f, "<text x=\"10\" y=\"38\" font-size=\"11\">columns: number of open folds; grey lines: Hamming-1 pairs; arrows: mechanical transitions (blue force, orange displacement, thick = avalanche)</text>\n");
    fprintf(f, "<text x=\"10\" y=\"52\" font-size=\"11\">colour: end slope theta / theta_ref (white 0, red same sign as theta_ref, blue opposite)</text>\n");
    for (e = 0; e < ne; ++e) {
        mft__graph_pos(s, edges[2 * e], cnt, maxc, &ax, &ay);
        mft__graph_pos(s, edges[2 * e + 1], cnt, maxc, &bx, &by);
        fprintf(f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#999\" stroke-width=\"1\"/>\n", ax, ay, bx, by);
    }
    for (e = 0; e < ntr; ++e) {
        int a = tr[e].from, b = tr[e].to;
        double dx, dy, d, mx, my;
        if (b < 0 || b == a) continue;
        mft__graph_pos(s, a, cnt, maxc, &ax, &ay);
        mft__graph_pos(s, b, cnt, maxc, &bx, &by);
        dx = bx - ax; dy = by - ay; d = sqrt(dx * dx + dy * dy);
        if (d <= 0.0) continue;
        mx = 0.5 * (ax + bx) - 0.2 * dy; my = 0.5 * (ay + by) + 0.2 * dx;
        fprintf(f, "<path d=\"M%.1f,%.1f Q%.1f,%.1f %.1f,%.1f\" fill=\"none\" stroke=\"%s\" stroke-width=\"%s\" marker-end=\"url(#%s)\" opacity=\"0.7\"/>\n",
                ax, ay, mx, my, bx - 19 * dx / d, by - 19 * dy / d, tr[e].ramp < 2 ? "#1f6fd0" : "#d07a1f",
                tr[e].nflip > 1 ? "2.2" : "1.2", tr[e].ramp < 2 ? "ar" : "ao");
    }
    for (i = 0; i < n; ++i) {
        mft__colour(theta_ref != 0.0 ? s[i].end.theta / theta_ref : 0.0, col);
        mft__graph_pos(s, i, cnt, maxc, &ax, &ay);
        fprintf(f, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"18\" fill=\"%s\" stroke=\"#333\"/>\n", ax, ay, col);
        fprintf(f, "<text x=\"%.1f\" y=\"%.1f\" font-size=\"12\" text-anchor=\"middle\">%s</text>\n", ax, ay + 4, s[i].label);
    }
    fprintf(f, "</svg>\n");
    return mft__file_close(f);
}

MFT__DEF mft_result mft_histogram(const double *v, int n, double lo, double hi, int nbins, int *counts)
{
    int i;
    if (!counts || nbins < 1) return MFT_ERR_ARG;
    for (i = 0; i < nbins; ++i) counts[i] = 0;
    if (!(hi > lo) || !mft__finite(hi - lo) || n < 0 || (n > 0 && !v)) return MFT_ERR_ARG;
    for (i = 0; i < n; ++i) {
        double fb = floor((v[i] - lo) / (hi - lo) * nbins); /* checked before the int conversion */
        int b;
        if (v[i] == hi) fb = nbins - 1;
        if (!(fb >= 0.0 && fb < (double)nbins)) continue; /* NaN, outside [lo, hi] */
        b = (int)fb;
        counts[b]++;
    }
    return MFT_OK;
}

MFT__DEF size_t mft_newton_deflated_workspace_size(int nx)
{
    if (nx < 1 || nx > 9 * MFT_MAX_MODULES + 1) return 0;
    return sizeof(double) * ((size_t)nx * nx + 2 * (size_t)nx) + sizeof(int) * (size_t)nx;
}

MFT__DEF mft_result mft_newton_deflated(const mft_model *M, const mft_load *load, double *x, const double *roots,
                                        int nroots, int ld, const mft_newton_opts *opts, mft_solve_info *info,
                                        void *work)
{
    mft_newton_opts o;
    mft_solve_info dummy;
    double *J, *r, *dx;
    int *piv, nx, it, i, k, st = MFT_ERR_NOT_CONVERGED;
    if (!info) info = &dummy;
    memset(info, 0, sizeof *info);
    if (!M || !x || mft_model_nx(M, MFT_CONTROL_FORCE) < 0)
        return (mft_result)(info->status = mft__fail(info->msg, MFT_ERR_ARG, "mft_newton_deflated: %s", !M ? "model is NULL" : !x ? "x is NULL" : "model not initialised"));
    if (nroots < 0 || (nroots > 0 && (!roots || ld < M->nq)))
        return (mft_result)(info->status = mft__fail(info->msg, MFT_ERR_ARG, "mft_newton_deflated: nroots = %d, ld = %d: need nroots >= 0 and, with roots, roots != NULL and ld >= nq = %d", nroots, ld, M->nq));
    if (opts) o = *opts; else memset(&o, 0, sizeof o);
    if ((st = mft__newton_resolve(&o, "opts->", info->msg)) != MFT_OK) return (mft_result)(info->status = st);
    if ((st = mft__load_check(load, "load->", info->msg)) != MFT_OK) return (mft_result)(info->status = st);
    st = MFT_ERR_NOT_CONVERGED;
    nx = mft_model_nx(M, load ? load->control : MFT_CONTROL_FORCE);
    J = (double *)mft__ws_begin(work, mft_newton_deflated_workspace_size(nx), M->alloc_ctx);
    if (!J) return (mft_result)(info->status = mft__fail(info->msg, MFT_ERR_NOMEM, "mft_newton_deflated: workspace allocation failed"));
    r = J + (size_t)nx * nx; dx = r + nx; piv = (int *)(void *)(dx + nx);
    for (it = 0; it < o.max_iter; ++it) {
        double res, wd = 0.0, tau, step;
        info->iterations++;
        if (mft_residual(M, load, x, r, J) != MFT_OK) { st = MFT_ERR_NONFINITE; break; }
        res = mft__maxabs(r, nx);
        for (i = 0; i < nx; ++i) dx[i] = -r[i];
        if (mft_lu_solve(nx, J, dx, piv) != MFT_OK) { st = MFT_ERR_SINGULAR; break; }
        /* w = grad log M = sum_i -2 (q - q_i) / (d^4 (1/d^2 + 1)) */
        for (k = 0; k < nroots; ++k) {
            double d2 = 0.0, c;
            for (i = 0; i < M->nq; ++i) { double t = x[i] - roots[(size_t)k * ld + i]; d2 += t * t; }
            if (d2 < 1e-300) d2 = 1e-300;
            c = -2.0 / (d2 * d2 * (1.0 / d2 + 1.0));
            for (i = 0; i < M->nq; ++i) wd += c * (x[i] - roots[(size_t)k * ld + i]) * dx[i];
        }
        tau = 1.0 - wd;
        tau = fabs(tau) > 1e-1 ? 1.0 / tau : (tau >= 0.0 ? 10.0 : -10.0);
        step = mft__maxabs(dx, M->nq) * fabs(tau) / (1.0 + mft__maxabs(x, M->nq));
        info->res_norm = res;
        info->step_norm = step;
        if (res < o.tol_res && step < o.tol_step) { st = MFT_OK; break; }
        for (i = 0; i < nx; ++i) x[i] += tau * dx[i];
    }
    for (i = 0; i < nx; ++i) if (!mft__finite(x[i])) st = MFT_ERR_NONFINITE;
    mft__ws_end(work, J, M->alloc_ctx);
    if (st == MFT_ERR_NOT_CONVERGED) (void)mft__fail(info->msg, st, "mft_newton_deflated: not converged in opts->max_iter = %d iterations", o.max_iter);
    else if (st != MFT_OK) (void)mft__fail(info->msg, st, "mft_newton_deflated: %s", mft_result_string(st));
    return (mft_result)(info->status = st);
}

/* 17 >>calibration : the calibration layer; define
 * MFT_NO_CALIBRATION to leave it out and embed only the mechanics */
#ifndef MFT_NO_CALIBRATION
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

static const char *const mft__cal_effect_names[MFT_CAL_EFFECT_COUNT] = {
    "damping", "friction", "gravity", "rest_offset", "compliance", "creep", "sensor_offset"};

MFT__DEF const char *mft_cal_effect_name(int effect)
{
    return (effect >= 0 && effect < MFT_CAL_EFFECT_COUNT) ? mft__cal_effect_names[effect]
                                                          : "baseline";
}

/* ---- >>calibration-parser ---------------------------------------------- */
/* Reader of measured data files (format and alias list: docs/CALIBRATION.md
 * section 1). One pass over the text; numbers are read by a C-locale reader
 * of its own (no strtod, no locale); trials and specimens are looked up in
 * hash tables, so the time is linear in the file size; the columns grow by
 * doubling and are compacted at the end to exactly what is kept. */
#include <errno.h>

#define MFT__RD_MAXF 64         /* fields per line (columns kept: 32)      */
#define MFT__RD_LIMIT 1e9       /* |value| limit of every measured column  */
#define MFT__RD_LEN_LIMIT 1e6   /* R, l, noise_sd [mm] limit               */

typedef struct mft__rd_fld { const char *s, *e; int quoted; } mft__rd_fld;

typedef struct mft__rd_hash { int *kv; size_t cap, count; } mft__rd_hash;

static const char *const mft__rd_colnames[MFT_CAL_COL_COUNT] = {"trial", "specimen", "t", "F",
                                                                "u", "ur", "theta"};

static void mft__rd_copy_clean(char *dst, size_t cap, const char *s, const char *e)
{
    size_t n = 0;
    while (s < e && n + 1 < cap) {
        unsigned char ch = (unsigned char)*s++;
        dst[n++] = (ch >= 32 && ch < 127) ? (char)ch : '?';
    }
    dst[n] = '\0';
}

static int mft__rd_fail(mft_cal_data *d, int line, int field, const char *msg, const char *detail)
{
    d->err_line = line;
    d->err_field = field;
    snprintf(d->msg, sizeof d->msg, "%s%s%s", msg, detail ? ": " : "", detail ? detail : "");
    return MFT_ERR_PARSE;
}

static int mft__rd_space(char ch) { return ch == ' ' || ch == '\t' || ch == '\r' || ch == '\v' || ch == '\f'; }

static void mft__rd_trim(const char **s, const char **e)
{
    while (*s < *e && mft__rd_space(**s)) ++*s;
    while (*e > *s && mft__rd_space((*e)[-1])) --*e;
}

static int mft__rd_lower(int c) { return (c >= 'A' && c <= 'Z') ? c + 32 : c; }

/* [s, e) equals word; ci: case-insensitive with ' ', '-' and '_' alike */
static int mft__rd_eq(const char *s, const char *e, const char *word, int ci)
{
    size_t n = strlen(word), i;
    if ((size_t)(e - s) != n) return 0;
    if (!ci) return memcmp(s, word, n) == 0;
    for (i = 0; i < n; ++i) {
        int a = mft__rd_lower((unsigned char)s[i]), b = mft__rd_lower((unsigned char)word[i]);
        if (a == ' ' || a == '-') a = '_';
        if (b == ' ' || b == '-') b = '_';
        if (a != b) return 0;
    }
    return 1;
}

/* double-double helpers (error-free transformations; no fma needed) */
static void mft__rd_dd_split(double a, double *hi, double *lo)
{
    double t = 134217729.0 * a; /* 2^27 + 1 */
    *hi = t - (t - a);
    *lo = a - *hi;
}

static void mft__rd_two_prod(double a, double b, double *p, double *e)
{
    double ah, al, bh, bl;
    *p = a * b;
    mft__rd_dd_split(a, &ah, &al);
    mft__rd_dd_split(b, &bh, &bl);
    *e = ((ah * bh - *p) + ah * bl + al * bh) + al * bl;
}

static void mft__rd_dd_mul(double ah, double al, double bh, double bl, double *rh, double *rl)
{
    double p, e, s;
    mft__rd_two_prod(ah, bh, &p, &e);
    e += ah * bl + al * bh;
    s = p + e;
    *rl = e - (s - p);
    *rh = s;
}

static void mft__rd_dd_sub(double ah, double al, double bh, double bl, double *rh, double *rl)
{
    double s = ah - bh, bb = s - ah, e = (ah - (s - bb)) + (-bh - bb), t;
    e += al - bl;
    t = s + e;
    *rl = e - (t - s);
    *rh = t;
}

/* C-locale number: [+-] digits [mark digits] [(e|E) [+-] digits], mark '.'
 * or, when allow_comma, ','. Reads from s, stops at e or the first char
 * that cannot continue the number (*end). Returns 0 or a reason:
 * 1 not a number, 2 hex, 3 inf/nan, 4 out of range, 5 both marks.
 * *mark receives the decimal mark used ('.', ',' or 0); the value is
 * multiplied by 10^shift before rounding (units such as kN, mm). Correctly
 * rounded for up to 15 significant digits and |exponent| <= 22 (one
 * operation on exact doubles); otherwise computed in double-double and
 * rounded once (correct except within about 2^-100 of a halfway case). */
static int mft__rd_number(const char *s, const char *e, int allow_comma, int shift, double *v,
                          const char **end, int *mark)
{
    static const double p10[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                   1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                   1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
    unsigned long long m = 0;
    long ex = 0, ee = 0;
    int neg = 0, nd = 0, sig = 0, mk = 0, eneg = 0;
    double x;
    const char *p = s;
    *mark = 0;
    if (p < e && (*p == '+' || *p == '-')) neg = *p++ == '-';
    if (p + 1 < e && p[0] == '0' && (p[1] == 'x' || p[1] == 'X')) return 2;
    if (p < e && (mft__rd_lower((unsigned char)*p) == 'i' || mft__rd_lower((unsigned char)*p) == 'n')) return 3;
    for (; p < e; ++p) {
        char c = *p;
        if (c >= '0' && c <= '9') {
            ++nd;
            if (sig < 19) {
                if (m || c != '0') { m = m * 10u + (unsigned)(c - '0'); ++sig; }
                if (mk) --ex;
            } else if (!mk) ++ex; /* digits beyond 19 are dropped */
        } else if ((c == '.' || (c == ',' && allow_comma))) {
            if (mk) return mk == c ? 1 : 5;
            mk = c;
        } else break;
    }
    if (nd == 0) return 1;
    if (p < e && (*p == 'e' || *p == 'E')) {
        const char *q = p + 1;
        if (q < e && (*q == '+' || *q == '-')) eneg = *q++ == '-';
        if (q < e && *q >= '0' && *q <= '9') {
            for (; q < e && *q >= '0' && *q <= '9'; ++q)
                if (ee < 100000) ee = ee * 10 + (*q - '0');
            ex += eneg ? -ee : ee;
            p = q;
        }
    }
    *end = p;
    *mark = mk;
    ex += shift; /* a unit that is a power of ten: exact */
    if (m == 0) x = 0.0;
    else if (ex > 330) return 4;
    else if (ex < -360) x = 0.0;
    else if (m <= 9007199254740992ULL && ex >= -22 && ex <= 22) /* exact operands: one rounding */
        x = ex >= 0 ? (double)m * p10[ex] : (double)m / p10[-ex];
    else if (ex > 290 || ex < -290) { /* far outside any measured value: plain scaling */
        long k = ex >= 0 ? ex : -ex;
        x = (double)m;
        while (k > 22) { x = ex > 0 ? x * 1e22 : x / 1e22; k -= 22; }
        x = ex > 0 ? x * p10[k] : x / p10[k];
        if (!mft__finite(x)) return 4;
    } else { /* double-double (about 106 bits): m exact, 10^|ex| to 2^-100, one final rounding */
        double mh = (double)m, ml, ph = 1.0, pl = 0.0, q1, q2, q3, rh, rl;
        long k = ex >= 0 ? ex : -ex;
        ml = (unsigned long long)mh <= m ? (double)(m - (unsigned long long)mh)
                             : -(double)((unsigned long long)mh - m);
        while (k > 0) {
            int j = k > 22 ? 22 : (int)k;
            mft__rd_dd_mul(ph, pl, p10[j], 0.0, &ph, &pl);
            k -= j;
        }
        if (ex >= 0) {
            mft__rd_dd_mul(mh, ml, ph, pl, &rh, &rl);
            x = rh;
        } else { /* long division: three quotient digits of about 53 bits */
            q1 = mh / ph;
            mft__rd_dd_mul(ph, pl, q1, 0.0, &rh, &rl);
            mft__rd_dd_sub(mh, ml, rh, rl, &rh, &rl);
            q2 = rh / ph;
            mft__rd_dd_mul(ph, pl, q2, 0.0, &q3, &pl);
            mft__rd_dd_sub(rh, rl, q3, pl, &rh, &rl);
            q3 = rh / ph;
            x = q1 + (q2 + q3);
        }
        if (!mft__finite(x)) return 4;
    }
    *v = neg ? -x : x;
    return 0;
}

static const char *mft__rd_num_reason(int why)
{
    switch (why) {
    case 2: return "hex numbers are not allowed";
    case 3: return "inf and nan are not allowed";
    case 4: return "number out of range";
    case 5: return "number has both '.' and ',' (no thousands separators)";
    default: return "field is not a number";
    }
}

/* a number filling [s, e) after trimming; 0 or a reason as above, 1 if
 * text is left over */
static int mft__rd_field_num(const char *s, const char *e, int allow_comma, int shift, double *v, int *mark)
{
    const char *end = s;
    int why;
    mft__rd_trim(&s, &e);
    if (s == e) return 1;
    why = mft__rd_number(s, e, allow_comma, shift, v, &end, mark);
    if (why) return why;
    return end == e ? 0 : 1;
}

/* split [p, q) on sep into at most cap fields, "..." quotes honoured (the
 * field is then the text inside them); returns the count (cap + 1 when
 * there are more), -1 on an unterminated quote */
static int mft__rd_split(const char *p, const char *q, char sep, mft__rd_fld *f, int cap)
{
    int n = 0;
    for (;;) {
        const char *s = p, *e;
        while (s < q && *s != sep && mft__rd_space(*s)) ++s;
        if (s < q && *s == '"') {
            const char *c = s + 1;
            for (;;) {
                while (c < q && *c != '"') ++c;
                if (c >= q) return -1;
                if (c + 1 < q && c[1] == '"') { c += 2; continue; }
                break;
            }
            e = c + 1;
            while (e < q && *e != sep) ++e;
            if (n < cap) { f[n].s = s + 1; f[n].e = c; f[n].quoted = 1; }
        } else {
            e = s;
            while (e < q && *e != sep) ++e;
            if (n < cap) { f[n].s = s; f[n].e = e; f[n].quoted = 0; mft__rd_trim(&f[n].s, &f[n].e); }
        }
        ++n;
        if (n > cap) return cap + 1;
        if (e >= q) break;
        p = e + 1;
    }
    return n;
}

/* field separator of a header-like line: tab, else ';', else ',' (outside quotes) */
static char mft__rd_sep_of(const char *p, const char *q)
{
    int tab = 0, semi = 0, inq = 0;
    for (; p < q; ++p) {
        if (*p == '"') inq = !inq;
        else if (!inq && *p == '\t') tab = 1;
        else if (!inq && *p == ';') semi = 1;
    }
    return tab ? '\t' : (semi ? ';' : ',');
}

/* ---- hash of int ids -> index (open addressing, linear probing) ---- */
static int mft__rd_hash_find(const mft__rd_hash *h, int key)
{
    size_t i;
    if (!h->cap) return -1;
    i = ((unsigned)key * 2654435761u) & (h->cap - 1);
    for (;;) {
        if (h->kv[2 * i + 1] < 0) return -1;
        if (h->kv[2 * i] == key) return h->kv[2 * i + 1];
        i = (i + 1) & (h->cap - 1);
    }
}

/* the value of key whose owner[value] is who (several entries may share a
 * key: the trials of one number in several specimens), or -1 */
static int mft__rd_hash_find_of(const mft__rd_hash *h, int key, const int *owner, int who)
{
    size_t i;
    if (!h->cap) return -1;
    i = ((unsigned)key * 2654435761u) & (h->cap - 1);
    for (;;) {
        int v = h->kv[2 * i + 1];
        if (v < 0) return -1;
        if (h->kv[2 * i] == key && owner[v] == who) return v;
        i = (i + 1) & (h->cap - 1);
    }
}

static int mft__rd_hash_put(mft__rd_hash *h, int key, int val, void *ctx)
{
    size_t i;
    if (2 * (h->count + 1) > h->cap) {
        size_t nc = h->cap ? 2 * h->cap : 64, k;
        int *kv = (int *)MFT_MALLOC(sizeof(int) * 2 * nc, ctx);
        if (!kv) return MFT_ERR_NOMEM;
        for (k = 0; k < nc; ++k) kv[2 * k + 1] = -1;
        for (k = 0; k < h->cap; ++k)
            if (h->kv[2 * k + 1] >= 0) {
                i = ((unsigned)h->kv[2 * k] * 2654435761u) & (nc - 1);
                while (kv[2 * i + 1] >= 0) i = (i + 1) & (nc - 1);
                kv[2 * i] = h->kv[2 * k];
                kv[2 * i + 1] = h->kv[2 * k + 1];
            }
        if (h->kv) MFT_FREE(h->kv, ctx);
        h->kv = kv;
        h->cap = nc;
    }
    i = ((unsigned)key * 2654435761u) & (h->cap - 1);
    while (h->kv[2 * i + 1] >= 0) i = (i + 1) & (h->cap - 1);
    h->kv[2 * i] = key;
    h->kv[2 * i + 1] = val;
    h->count++;
    return MFT_OK;
}

/* grow *p (elements of size el, *cap of them used as storage) to hold need */
static int mft__rd_grow(void **p, size_t *cap, size_t need, size_t el, void *ctx)
{
    size_t nc;
    void *q;
    if (need <= *cap) return MFT_OK;
    nc = *cap ? *cap : 256;
    while (nc < need) nc *= 2;
    if (nc > ((size_t)-1) / 4 / el) return MFT_ERR_NOMEM;
    q = MFT_MALLOC(nc * el, ctx);
    if (!q) return MFT_ERR_NOMEM;
    if (*p) {
        memcpy(q, *p, *cap * el);
        MFT_FREE(*p, ctx);
    }
    *p = q;
    *cap = nc;
    return MFT_OK;
}

/* ---- units ---- */
/* unit text u (brackets and quotes stripped) for quantity kind: 0 time,
 * 1 force, 2 length, 3 angle; returns the factor to s, N, mm, rad, or 0 */
static double mft__rd_unit(const char *s, const char *e, int kind)
{
    /* the micro and degree signs in UTF-8, and as the single bytes of
     * Latin-1 / Windows-1252 (0xB5, 0xB0), which many machine exports use */
    static const char *const nm[4][7] = {{"s", "sec", "ms", "min", "h", NULL, NULL},
                                         {"N", "kN", "mN", NULL, NULL, NULL, NULL},
                                         {"mm", "m", "cm", "um", "\xC2\xB5m", "\xCE\xBCm", "\xB5m"},
                                         {"rad", "mrad", "deg", "\xC2\xB0", "\xB0", NULL, NULL}};
    static const double fac[4][7] = {{1, 1, 1e-3, 60, 3600, 0, 0},
                                     {1, 1e3, 1e-3, 0, 0, 0, 0},
                                     {1, 1e3, 10, 1e-3, 1e-3, 1e-3, 1e-3},
                                     {1, 1e-3, MFT__PI / 180.0, MFT__PI / 180.0, MFT__PI / 180.0, 0, 0}};
    int i;
    for (;;) {
        mft__rd_trim(&s, &e);
        if (e - s >= 2 && ((*s == '(' && e[-1] == ')') || (*s == '[' && e[-1] == ']') ||
                           (*s == '"' && e[-1] == '"'))) { ++s; --e; continue; }
        break;
    }
    if (s == e) return 1.0; /* no unit given: the canonical one */
    if (kind < 0 || kind > 3) return 1.0;
    for (i = 0; i < 7 && nm[kind][i]; ++i)
        if (mft__rd_eq(s, e, nm[kind][i], 0)) return fac[kind][i];
    return 0.0;
}

static int mft__rd_kind(int col)
{
    return col == MFT_CAL_COL_T ? 0 : col == MFT_CAL_COL_F ? 1 : col == MFT_CAL_COL_THETA ? 3
         : (col == MFT_CAL_COL_U || col == MFT_CAL_COL_UR) ? 2 : -1;
}

static const char *mft__rd_unit_list(int kind)
{
    return kind == 0 ? "s, ms, min, h" : kind == 1 ? "N, kN, mN" : kind == 2 ? "mm, m, cm, um"
         : "rad, mrad, deg";
}

/* ---- column names ---- */
/* Alias list (docs/CALIBRATION.md section 1): one-letter names match
 * exactly, the others case-insensitively with ' ', '-', '_' alike. */
static int mft__rd_alias(const char *s, const char *e)
{
    static const char *const al[] = {
        "trial", "trial_id", "trial_no", "test_no", "run", "cycle", NULL,
        "specimen", "specimen_id", "specimen_no", "sample", "sample_id", "sample_no", NULL,
        "t", "time", "time_s", "test_time", "elapsed_time", NULL,
        "F", "force", "load", "standard_force", "force_n", "load_n", "f_n", NULL,
        "u", "extension", "displacement", "position", "crosshead", "crosshead_position",
        "standard_travel", "elongation", "u_mm", "extension_mm", "displacement_mm", NULL,
        "ur", "u_r", "radial_displacement", NULL,
        "theta", "end_slope", "slope", NULL};
    int c = 0, i = 0;
    for (c = 0; c < MFT_CAL_COL_COUNT; ++c, ++i)
        for (; al[i]; ++i)
            if (mft__rd_eq(s, e, al[i], al[i][1] != '\0')) return c;
    return -1;
}

/* split a header field "Load (kN)" / "Load [kN]" / "Load/kN" into name and
 * unit (after a '/' only a unit the reader knows: "Load/Unload" stays a name) */
static void mft__rd_name_unit(const char *s, const char *e, const char **ne, const char **us)
{
    const char *p = e;
    *ne = e;
    *us = e;
    for (p = e; p > s && p[-1] != '/'; --p) {}
    if (p > s + 1) { /* p: after the last '/' */
        const char *a = p, *b = e;
        int kind;
        mft__rd_trim(&a, &b);
        for (kind = 0; kind < 4 && a < b; ++kind)
            if (mft__rd_unit(a, b, kind) != 0.0) {
                *ne = p - 1;
                *us = p;
                while (*ne > s && mft__rd_space((*ne)[-1])) --*ne;
                return;
            }
    }
    p = e;
    if (s < e && (e[-1] == ')' || e[-1] == ']')) {
        char open = e[-1] == ')' ? '(' : '[';
        for (p = e - 1; p > s; --p)
            if (p[-1] == open) break;
        if (p > s + 1) {
            *ne = p - 1;
            *us = p - 1;
            while (*ne > s && mft__rd_space((*ne)[-1])) --*ne;
        }
    }
}

/* parsed reading options */
typedef struct mft__rd_opts {
    const char *cs[MFT_CAL_COL_COUNT], *ce[MFT_CAL_COL_COUNT]; /* --columns names */
    double sign[MFT_CAL_COL_COUNT];
    int sign_set;              /* the sign option was given: it wins over a "sign:" key */
    const char *setup;         /* the setup option (checked), applied after each file */
} mft__rd_opts;

static int mft__rd_setup(mft_cal_data *d, const char *setup);

static int mft__rd_target(const char *s, const char *e)
{
    int c;
    for (c = 0; c < MFT_CAL_COL_COUNT; ++c)
        if (mft__rd_eq(s, e, mft__rd_colnames[c], 0)) return c;
    return -1;
}

static int mft__rd_opts_parse(mft_cal_data *d, const mft_cal_read_opts *ro, mft__rd_opts *o)
{
    int c;
    char det[48];
    memset(o, 0, sizeof *o);
    for (c = 0; c < MFT_CAL_COL_COUNT; ++c) o->sign[c] = 1.0;
    if (!ro) return MFT_OK;
    if (ro->setup) { /* checked on a scratch data set: a bad option fails before any file is read */
        mft_cal_data scratch;
        memset(&scratch, 0, sizeof scratch);
        if (mft__rd_setup(&scratch, ro->setup)) {
            memcpy(d->msg, scratch.msg, sizeof d->msg);
            return MFT_ERR_ARG;
        }
        o->setup = ro->setup;
    }
    if (ro->columns) {
        const char *p = ro->columns, *q = p + strlen(p);
        while (p < q) {
            const char *e = p, *eq, *ts, *te, *ns, *ne;
            while (e < q && *e != ',') ++e;
            for (eq = p; eq < e && *eq != '='; ++eq) {}
            ts = p; te = eq; ns = eq < e ? eq + 1 : e; ne = e;
            mft__rd_trim(&ts, &te);
            mft__rd_trim(&ns, &ne);
            mft__rd_copy_clean(det, sizeof det, p, e);
            if (eq == e || ns == ne) {
                snprintf(d->msg, sizeof d->msg, "columns option: '%s' is not COLUMN=NAME", det);
                return MFT_ERR_ARG;
            }
            c = mft__rd_target(ts, te);
            if (c < 0) {
                snprintf(d->msg, sizeof d->msg,
                         "columns option: '%s': column must be trial, specimen, t, F, u, ur or theta", det);
                return MFT_ERR_ARG;
            }
            if (o->cs[c]) {
                snprintf(d->msg, sizeof d->msg, "columns option: %s given twice", mft__rd_colnames[c]);
                return MFT_ERR_ARG;
            }
            o->cs[c] = ns;
            o->ce[c] = ne;
            p = e < q ? e + 1 : e;
        }
    }
    if (ro->sign) {
        const char *p = ro->sign, *q = p + strlen(p);
        o->sign_set = 1;
        if (mft__rd_eq(p, q, "compression-positive", 1) || mft__rd_eq(p, q, "compression", 1)) {
            o->sign[MFT_CAL_COL_F] = o->sign[MFT_CAL_COL_U] = -1.0;
            return MFT_OK;
        }
        while (p < q) {
            const char *e = p, *eq, *ts, *te, *vs, *ve;
            while (e < q && *e != ',') ++e;
            for (eq = p; eq < e && *eq != '='; ++eq) {}
            ts = p; te = eq; vs = eq < e ? eq + 1 : e; ve = e;
            mft__rd_trim(&ts, &te);
            mft__rd_trim(&vs, &ve);
            c = mft__rd_target(ts, te);
            mft__rd_copy_clean(det, sizeof det, p, e);
            if (c < MFT_CAL_COL_F || !(mft__rd_eq(vs, ve, "-1", 0) || mft__rd_eq(vs, ve, "+1", 0) ||
                                       mft__rd_eq(vs, ve, "1", 0))) {
                snprintf(d->msg, sizeof d->msg,
                         "sign option: '%s': use compression-positive or COLUMN=-1 with F, u, ur, theta", det);
                return MFT_ERR_ARG;
            }
            o->sign[c] = *vs == '-' ? -1.0 : 1.0;
            p = e < q ? e + 1 : e;
        }
    }
    return MFT_OK;
}

/* ---- set-up keys ---- */
#define MFT__RD_NKEY 17
static const char *const mft__rd_keys[MFT__RD_NKEY] = {
    "structure", "folds", "modules", "R", "l", "beta_deg", "control", "gravity", "noise_sd", "specimen",
    "sign", "radius", "orientation", "diameter", "control_mode", "number_of_folds", "command"};
/* keys 11..15 are other names of the keys 0..10 (a diameter is halved);
 * key 16 is the command's kind (11) */
static const int mft__rd_key_of[MFT__RD_NKEY] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 3, 7, 3, 6, 1, 11};

/* value text [vs, ve) = number and optional unit; kind as mft__rd_unit */
static int mft__rd_key_num(const char *vs, const char *ve, int kind, double *x, int *bad_unit)
{
    const char *end = vs;
    int mark;
    double f;
    *bad_unit = 0;
    mft__rd_trim(&vs, &ve);
    if (vs == ve || mft__rd_number(vs, ve, 1, 0, x, &end, &mark)) return 0;
    if (end == ve) return 1;
    if (kind < 0) return 0;
    f = mft__rd_unit(end, ve, kind);
    if (f == 0.0) { *bad_unit = 1; return 0; }
    *x *= f;
    return 2; /* a unit was given */
}

/* the "command" key: ramp, or stepwise with the trial numbers it applies
 * to (none listed: every trial), e.g. "stepwise 2 5" or "stepwise 2, 5" */
static int mft__rd_command(mft_cal_data *d, int line, const char *vs, const char *ve)
{
    static const char *const why = "command must be ramp or stepwise, optionally followed by the trial numbers "
                                   "it applies to (e.g. stepwise 2 5)";
    const char *a = vs;
    int bu = 0;
    d->nstep_ids_ = 0;
    if (mft__rd_eq(vs, ve, "ramp", 1)) { d->command_ = 0; return MFT_OK; }
    if (ve - vs < 8 || !mft__rd_eq(vs, vs + 8, "stepwise", 1) ||
        (ve > vs + 8 && vs[8] != ' ' && vs[8] != ',' && vs[8] != '\t'))
        return mft__rd_fail(d, line, 0, why, "command");
    d->command_ = 1;
    for (a = vs + 8; a < ve;) {
        const char *b;
        double x;
        while (a < ve && (*a == ' ' || *a == ',' || *a == '\t')) ++a;
        if (a == ve) break;
        for (b = a; b < ve && *b != ' ' && *b != ',' && *b != '\t'; ++b) {}
        if (!mft__rd_key_num(a, b, -1, &x, &bu) || x != floor(x) || fabs(x) > 1e9)
            return mft__rd_fail(d, line, 0, why, "command");
        if (d->nstep_ids_ >= MFT_CAL_MAX_STEP_IDS)
            return mft__rd_fail(d, line, 0, "command: at most 64 trial numbers (stepwise alone: every trial)", "command");
        d->step_ids_[d->nstep_ids_++] = (int)x;
        a = b;
    }
    return MFT_OK;
}

/* "key: value" in [p, q) (after '#' or a preamble line); after_data: a
 * data row was read already (a set-up key is then an error) */
static int mft__rd_key(mft_cal_data *d, int line, const char *p, const char *q, unsigned *seen,
                       int after_data, int *spec_key, int *has_spec_key)
{
    static const char *const grav[MFT_CAL_GRAVITY_COUNT] = {"none", "free_end_down", "free_end_up",
                                                           "horizontal"};
    const char *colon = p, *ks, *ke, *vs, *ve;
    char det[96];
    int idx = -1, i, bu = 0, half;
    double x = 0.0;
    while (colon < q && *colon != ':') ++colon;
    if (colon == q) return MFT_OK; /* a plain comment */
    ks = p; ke = colon; vs = colon + 1; ve = q;
    mft__rd_trim(&ks, &ke);
    mft__rd_trim(&vs, &ve);
    if (ks == ke) return MFT_OK;
    for (i = 0; i < MFT__RD_NKEY; ++i)
        if (mft__rd_eq(ks, ke, mft__rd_keys[i], 1)) idx = i;
    half = idx == 13; /* diameter */
    if (idx >= 0) idx = mft__rd_key_of[idx];
    if (idx < 0) {
        if (d->nignored < MFT_CAL_MAX_IGNORED)
            mft__rd_copy_clean(d->ignored[d->nignored], sizeof d->ignored[0], ks, ve);
        d->nignored++;
        return MFT_OK;
    }
    mft__rd_copy_clean(det, sizeof det, ks, ke);
    if (after_data)
        return mft__rd_fail(d, line, 0, "set-up key after the data rows (declare it before the header)", det);
    if (*seen & (1u << idx)) return mft__rd_fail(d, line, 0, "duplicate key", det);
    *seen |= 1u << idx;
    d->key_line_[idx] = line;
    switch (idx) {
    case 0:
        if (mft__rd_eq(vs, ve, "cft", 1)) d->structure = 0;
        else if (mft__rd_eq(vs, ve, "mft", 1)) d->structure = 1;
        else return mft__rd_fail(d, line, 0, "structure must be cft or mft", NULL);
        break;
    case 1: case 2:
        if (!mft__rd_key_num(vs, ve, -1, &x, &bu) || x != floor(x) || x < 1 || x > MFT_CAL_MAX_FOLDS)
            return mft__rd_fail(d, line, 0, "must be an integer in 1..64", det);
        if (idx == 1) d->folds = (int)x; else d->modules = (int)x;
        break;
    case 3: case 4: case 8:
        if (!mft__rd_key_num(vs, ve, 2, &x, &bu)) {
            if (bu) {
                size_t n = strlen(det);
                snprintf(det + n, sizeof det - n, " (unit must be one of %s)", mft__rd_unit_list(2));
                return mft__rd_fail(d, line, 0, "unknown unit", det);
            }
            return mft__rd_fail(d, line, 0, "must be a number, optionally with a unit (e.g. 2 mm)", det);
        }
        if (idx == 8) {
            if (!(x >= 0.0 && x <= MFT__RD_LEN_LIMIT))
                return mft__rd_fail(d, line, 0, "must be in [0, 1e6] mm", det);
            d->noise_sd = x;
        } else {
            if (half) x *= 0.5;
            if (!(x > 0.0 && x <= MFT__RD_LEN_LIMIT))
                return mft__rd_fail(d, line, 0, "must be a length in (0, 1e6] mm", det);
            if (idx == 3) d->R = x; else d->l = x;
        }
        break;
    case 5:
        i = mft__rd_key_num(vs, ve, 3, &x, &bu);
        if (!i) return mft__rd_fail(d, line, 0, "beta_deg must be a number in (0, 90) (degrees)", NULL);
        if (i == 2) x *= 180.0 / MFT__PI; /* a unit was given: from rad back to degrees */
        if (!(x > 0.0 && x < 90.0))
            return mft__rd_fail(d, line, 0, "beta_deg must be a number in (0, 90) (degrees)", NULL);
        d->beta_deg = x;
        break;
    case 6:
        {   /* the words testing machines use for the controlled quantity */
            static const char *const wf[] = {"force", "load", "force_control", "load_control", NULL};
            static const char *const wd[] = {"displacement", "position", "crosshead", "stroke", "extension",
                                             "displacement_control", "position_control", "crosshead_control",
                                             "stroke_control", NULL};
            int v = -1;
            for (i = 0; wf[i]; ++i) if (mft__rd_eq(vs, ve, wf[i], 1)) v = 0;
            for (i = 0; wd[i]; ++i) if (mft__rd_eq(vs, ve, wd[i], 1)) v = 1;
            if (v < 0)
                return mft__rd_fail(d, line, 0,
                                    "control must be force or displacement (also read: load, position, crosshead, "
                                    "stroke, extension)", NULL);
            d->control = v;
        }
        break;
    case 7:
        for (i = 0; i < MFT_CAL_GRAVITY_COUNT; ++i)
            if (mft__rd_eq(vs, ve, grav[i], 1)) break;
        if (i == MFT_CAL_GRAVITY_COUNT)
            return mft__rd_fail(d, line, 0, "gravity must be none, free_end_down, free_end_up or horizontal", NULL);
        d->gravity = i;
        break;
    case 9: /* specimen: an integer, or a label ending in one ("CFT-3") */
        {
            const char *a = vs;
            while (a < ve && ((*a >= 'A' && *a <= 'Z') || (*a >= 'a' && *a <= 'z') || *a == '-' ||
                              *a == '_' || *a == ' ' || *a == '#'))
                ++a;
            if (a > vs && a < ve && a[-1] == '-') --a; /* "CFT-3" is specimen 3, not -3 */
            if (a > vs && a < ve && *a == '-') ++a;
            if (!mft__rd_key_num(a, ve, -1, &x, &bu) || x != floor(x) || fabs(x) > 1e9)
                return mft__rd_fail(d, line, 0, "must be an integer (or a label ending in one, e.g. CFT-3)", det);
        }
        *spec_key = (int)x;
        *has_spec_key = 1;
        break;
    case 11:
        return mft__rd_command(d, line, vs, ve);
    default: /* sign convention of the file */
        if (mft__rd_eq(vs, ve, "compression positive", 1) || mft__rd_eq(vs, ve, "compression_positive", 1))
            d->sign_key_ = -1;
        else if (mft__rd_eq(vs, ve, "tension positive", 1) || mft__rd_eq(vs, ve, "tension_positive", 1))
            d->sign_key_ = 1;
        else
            return mft__rd_fail(d, line, 0, "sign must be tension positive or compression positive", NULL);
        break;
    }
    return MFT_OK;
}

/* the setup option "key=value,key=value" applied to d (a value given here
 * replaces the file's); MFT_ERR_ARG with msg "setup option: ..." */
static int mft__rd_setup(mft_cal_data *d, const char *setup)
{
    const char *p = setup, *q = setup + strlen(setup);
    unsigned seen = 0;
    int dummy = 0, has = 0;
    while (p < q) {
        const char *e = p, *eq, *ks, *ke;
        char buf[128], det[64];
        int idx = -1, i, n;
        while (e < q && *e != ',' && *e != ';') ++e;
        for (eq = p; eq < e && *eq != '='; ++eq) {}
        ks = p; ke = eq;
        mft__rd_trim(&ks, &ke);
        mft__rd_copy_clean(det, sizeof det, p, e);
        for (i = 0; eq < e && i < MFT__RD_NKEY; ++i)
            if (mft__rd_eq(ks, ke, mft__rd_keys[i], 1)) idx = mft__rd_key_of[i];
        if (eq == e || idx < 0 || idx == 9 || idx == 10) {
            snprintf(d->msg, sizeof d->msg, "setup option: '%.30s': use KEY=VALUE, KEY one of structure, folds, "
                     "modules, R, l, beta_deg, control, gravity, noise_sd, command", det);
            return MFT_ERR_ARG;
        }
        n = snprintf(buf, sizeof buf, "%.*s: %.*s", (int)(eq - p), p, (int)(e - eq - 1), eq + 1);
        if (n < 0 || n >= (int)sizeof buf ||
            mft__rd_key(d, 0, buf, buf + n, &seen, 0, &dummy, &has) != MFT_OK) {
            char m[sizeof d->msg];
            memcpy(m, d->msg, sizeof m);
            if (n < 0 || n >= (int)sizeof buf) snprintf(m, sizeof m, "too long");
            snprintf(d->msg, sizeof d->msg, "setup option: '%.40s': %.100s", det, m);
            d->err_line = 0;
            return MFT_ERR_ARG;
        }
        d->key_line_[idx] = d->header_line_ > 0 ? d->header_line_ : 1; /* declared, for several files */
        p = e < q ? e + 1 : e;
    }
    return MFT_OK;
}

/* a preamble line (no '#') that may be "Key: value unit", possibly quoted or
 * with the value in the next field: quotes dropped, separators after the
 * colon read as spaces */
static int mft__rd_preamble(mft_cal_data *d, int line, const char *p, const char *q, unsigned *seen,
                            int *spec_key, int *has_spec_key)
{
    char buf[256];
    size_t n = 0;
    int after_colon = 0;
    const char *s;
    for (s = p; s < q && n + 1 < sizeof buf; ++s) {
        char c = *s;
        if (c == '"') continue;
        if (after_colon && (c == '\t' || c == ';')) c = ' ';
        if (c == ':') after_colon = 1;
        buf[n++] = c;
    }
    if (s < q) return MFT_OK; /* too long for a set-up line: text */
    buf[n] = '\0';
    {
        /* a comma straight after the colon is a field separator too */
        char *c = strchr(buf, ':');
        if (c) {
            char *r = c + 1;
            while (*r == ' ') ++r;
            if (*r == ',') {
                for (; *r; ++r)
                    if (*r == ',') *r = ' ';
            }
        }
    }
    return mft__rd_key(d, line, buf, buf + n, seen, 0, spec_key, has_spec_key);
}

/* [p, q) is the same text as [s, e) */
static int mft__rd_same(const char *p, const char *q, const char *s, const char *e)
{
    return s && (size_t)(q - p) == (size_t)(e - s) && memcmp(p, s, (size_t)(q - p)) == 0;
}

/* a data-section line whose first field is "Key: ..." (a letter first) */
static int mft__rd_key_line(const mft__rd_fld *f, int nf)
{
    const char *c;
    if (nf < 1 || f[0].s == f[0].e) return 0;
    if (!((*f[0].s >= 'A' && *f[0].s <= 'Z') || (*f[0].s >= 'a' && *f[0].s <= 'z'))) return 0;
    for (c = f[0].s; c < f[0].e; ++c)
        if (*c == ':') return 1;
    return 0;
}

/* A "Key: value" line among the data rows, as exports of several blocks
 * write them (a block per specimen, each with its preamble): unknown keys are
 * kept as ignored, "specimen" starts the rows of that specimen (when the file
 * has no specimen column), and a set-up key may repeat the value the earlier
 * rows were read with but not change it. */
static int mft__rd_block_key(mft_cal_data *d, int line, const char *p, const char *q, int *spec_key,
                             int *has_spec_key, int *new_block)
{
    mft_cal_data copy = *d, *tmp = &copy; /* the key reader writes scalars only */
    unsigned seen = 0;
    int sk = *spec_key, hk = 0, rc, i;
    rc = mft__rd_preamble(tmp, line, p, q, &seen, &sk, &hk);
    if (rc) {
        d->err_line = tmp->err_line;
        d->err_field = tmp->err_field;
        memcpy(d->msg, tmp->msg, sizeof d->msg);
    } else if (tmp->structure != d->structure || tmp->folds != d->folds || tmp->modules != d->modules ||
               tmp->R != d->R || tmp->l != d->l || tmp->beta_deg != d->beta_deg || tmp->control != d->control ||
               tmp->gravity != d->gravity || tmp->noise_sd != d->noise_sd || tmp->sign_key_ != d->sign_key_ ||
               tmp->command_ != d->command_ || tmp->nstep_ids_ != d->nstep_ids_ ||
               memcmp(tmp->step_ids_, d->step_ids_, sizeof(int) * (size_t)d->nstep_ids_) != 0) {
        for (i = 0; i < 12 && !(seen & (1u << i)); ++i) {}
        rc = mft__rd_fail(d, line, 0, "set-up key among the data rows changes the value the rows above were read "
                          "with", i == 11 ? "command" : mft__rd_keys[i < 11 ? i : 0]);
    } else {
        d->nignored = tmp->nignored;
        memcpy(d->ignored, tmp->ignored, sizeof d->ignored);
        if (hk) {
            *new_block = 1;
            *spec_key = sk;
            *has_spec_key = 1;
        }
    }
    return rc;
}

/* ---- the parser ---- */
typedef struct mft__rd_state {
    double *block;             /* kept columns, rowcap rows each */
    double *cv[MFT_CAL_COL_COUNT];
    size_t rowcap, trcap, spcap;
    int *ts, *tid, *tsp, *sid;
    mft__rd_hash trials, specs;
} mft__rd_state;

static void mft__rd_state_free(mft__rd_state *st, void *ctx)
{
    if (st->block) MFT_FREE(st->block, ctx);
    if (st->ts) MFT_FREE(st->ts, ctx);
    if (st->tid) MFT_FREE(st->tid, ctx);
    if (st->tsp) MFT_FREE(st->tsp, ctx);
    if (st->sid) MFT_FREE(st->sid, ctx);
    if (st->trials.kv) MFT_FREE(st->trials.kv, ctx);
    if (st->specs.kv) MFT_FREE(st->specs.kv, ctx);
    memset(st, 0, sizeof *st);
}

/* trial_stepwise from the "command" key: every trial, or those whose trial
 * number it lists (a number no trial of the file has is an error) */
static int mft__rd_stepwise(mft_cal_data *d)
{
    int t, k;
    for (t = 0; t < d->ntrial; ++t) d->trial_stepwise[t] = d->command_ && d->nstep_ids_ == 0;
    for (k = 0; k < d->nstep_ids_; ++k) {
        int hit = 0;
        char det[64];
        for (t = 0; t < d->ntrial; ++t)
            if (d->trial_id[t] == d->step_ids_[k]) d->trial_stepwise[t] = hit = 1;
        snprintf(det, sizeof det, "command: trial %d", d->step_ids_[k]);
        if (!hit) return mft__rd_fail(d, d->key_line_[11], 0, "stepwise names a trial number the file does not hold", det);
    }
    return MFT_OK;
}

/* the column block (columns moved down to n rows each, in place) and the
 * trial arrays (copied to one exact allocation) become the data set */
static int mft__rd_compact(mft_cal_data *d, mft__rd_state *st, void *ctx)
{
    size_t ni = 4 * (size_t)d->ntrial + 1 + (size_t)d->nspec, off = 0;
    int c;
    int *im = (int *)MFT_MALLOC(sizeof(int) * ni, ctx);
    if (!im) return MFT_ERR_NOMEM;
    for (c = 0; c < MFT_CAL_COL_COUNT; ++c) {
        d->col[c] = NULL;
        if (!d->has[c]) continue;
        d->col[c] = st->block + off;
        if (d->col[c] != st->cv[c]) memmove(d->col[c], st->cv[c], sizeof(double) * (size_t)d->n);
        off += (size_t)d->n;
    }
    d->trial_start = im;
    d->trial_id = im + d->ntrial + 1;
    d->trial_spec = im + 2 * d->ntrial + 1;
    d->trial_stepwise = im + 3 * d->ntrial + 1;
    d->spec_id = im + 4 * d->ntrial + 1;
    memcpy(d->trial_start, st->ts, sizeof(int) * (size_t)d->ntrial);
    d->trial_start[d->ntrial] = d->n;
    memcpy(d->trial_id, st->tid, sizeof(int) * (size_t)d->ntrial);
    memcpy(d->trial_spec, st->tsp, sizeof(int) * (size_t)d->ntrial);
    memcpy(d->spec_id, st->sid, sizeof(int) * (size_t)d->nspec);
    d->mem_d = st->block;
    st->block = NULL;
    d->mem_i = im;
    return mft__rd_stepwise(d);
}

static void mft__rd_reset(mft_cal_data *d, void *alloc_ctx)
{
    int c;
    memset(d, 0, sizeof *d);
    d->alloc_ctx = alloc_ctx;
    d->noise_sd = -1.0;
    d->err_file = -1;
    d->sep = ',';
    for (c = 0; c < MFT_CAL_COL_COUNT; ++c) d->unit_factor[c] = 1.0;
}

/* keep the error, drop everything else */
static int mft__rd_failed(mft_cal_data *d, int rc)
{
    int el = d->err_line, ef = d->err_field, efile = d->err_file;
    char msg[sizeof d->msg];
    void *ctx = d->alloc_ctx;
    memcpy(msg, d->msg, sizeof msg);
    mft_cal_data_free(d);
    mft__rd_reset(d, ctx);
    d->err_line = el;
    d->err_field = ef;
    d->err_file = efile;
    memcpy(d->msg, msg, sizeof msg);
    return rc;
}

MFT__DEF void mft_cal_data_free(mft_cal_data *d)
{
    if (!d) return;
    if (d->mem_d) MFT_FREE(d->mem_d, d->alloc_ctx);
    if (d->mem_i) MFT_FREE(d->mem_i, d->alloc_ctx);
    d->mem_d = d->mem_i = NULL;
    d->n = d->ntrial = d->nspec = 0;
    memset(d->col, 0, sizeof d->col);
    d->trial_start = d->trial_id = d->trial_spec = d->spec_id = d->trial_stepwise = NULL;
}

/* two ranges equal, case-insensitive with ' ', '-', '_' alike */
static int mft__rd_eqr(const char *s, const char *e, const char *s2, const char *e2)
{
    size_t i, n = (size_t)(e - s);
    if ((size_t)(e2 - s2) != n) return 0;
    for (i = 0; i < n; ++i) {
        int a = mft__rd_lower((unsigned char)s[i]), b = mft__rd_lower((unsigned char)s2[i]);
        if (a == ' ' || a == '-') a = '_';
        if (b == ' ' || b == '-') b = '_';
        if (a != b) return 0;
    }
    return 1;
}

static void mft__rd_col_label(char *buf, size_t cap, const mft_cal_data *d, int c)
{
    if (d->colname[c][0] && strcmp(d->colname[c], mft__rd_colnames[c]) != 0)
        snprintf(buf, cap, "column %s (%s)", d->colname[c], mft__rd_colnames[c]);
    else
        snprintf(buf, cap, "column %s", mft__rd_colnames[c]);
}

/* Resolve the names of a header-like line. Returns 1 if it is the header
 * (F and u resolve), 0 if not; *rc set on an error in a header. */
static int mft__rd_header(mft_cal_data *d, const mft__rd_opts *o, const mft__rd_fld *f, int nf,
                          int *colmap, double *hunit, int line, int *rc)
{
    int i, c, pos[MFT_CAL_COL_COUNT], dup = -1, dupk = 0;
    char det[96];
    *rc = MFT_OK;
    for (c = 0; c < MFT_CAL_COL_COUNT; ++c) pos[c] = -1;
    for (i = 0; i < nf; ++i) {
        const char *ne, *us;
        int k = -1;
        colmap[i] = -1;
        hunit[i] = 1.0;
        mft__rd_name_unit(f[i].s, f[i].e, &ne, &us);
        for (c = 0; c < MFT_CAL_COL_COUNT && k < 0; ++c)
            if (o->cs[c] && (mft__rd_eqr(f[i].s, ne, o->cs[c], o->ce[c]) ||
                             mft__rd_eqr(f[i].s, f[i].e, o->cs[c], o->ce[c])))
                k = c;
        if (k < 0) {
            k = mft__rd_alias(f[i].s, ne);
            if (k >= 0 && o->cs[k]) k = -1; /* named by the option instead */
        }
        if (k >= 0 && pos[k] >= 0) {
            if (dup < 0) { dup = i; dupk = k; }
            continue;
        }
        if (k >= 0) {
            pos[k] = i;
            colmap[i] = k;
            if (us < f[i].e) {
                int kind = mft__rd_kind(k);
                double fac = mft__rd_unit(us, f[i].e, kind);
                if (fac == 0.0) { hunit[i] = -1.0; } /* checked once this is the header */
                else hunit[i] = fac;
            }
        }
    }
    if (pos[MFT_CAL_COL_F] < 0 || pos[MFT_CAL_COL_U] < 0) return 0;
    if (dup >= 0) {
        size_t n;
        mft__rd_copy_clean(det, sizeof det, f[dup].s, f[dup].e);
        n = strlen(det);
        snprintf(det + n, sizeof det - n, " read as %s like field %d", mft__rd_colnames[dupk], pos[dupk] + 1);
        *rc = mft__rd_fail(d, line, dup + 1, "duplicate column", det);
        return 1;
    }
    for (c = 0; c < MFT_CAL_COL_COUNT; ++c)
        if (o->cs[c] && pos[c] < 0) {
            mft__rd_copy_clean(det, sizeof det, o->cs[c], o->ce[c]);
            *rc = mft__rd_fail(d, line, 0, "columns option names a column the header does not have", det);
            return 1;
        }
    for (i = 0; i < nf; ++i) {
        const char *ne, *us;
        mft__rd_name_unit(f[i].s, f[i].e, &ne, &us);
        c = colmap[i];
        if (c < 0) {
            if (f[i].s == f[i].e && i == nf - 1) continue; /* trailing separator */
            if (d->nignored < MFT_CAL_MAX_IGNORED) {
                memcpy(d->ignored[d->nignored], "column ", 8);
                mft__rd_copy_clean(d->ignored[d->nignored] + 7, sizeof d->ignored[0] - 7, f[i].s, f[i].e);
            }
            d->nignored++;
            continue;
        }
        d->has[c] = 1;
        mft__rd_copy_clean(d->colname[c], sizeof d->colname[0], f[i].s, ne);
        if (hunit[i] < 0.0) {
            char lab[64];
            int kind = mft__rd_kind(c);
            mft__rd_col_label(lab, sizeof lab, d, c);
            mft__rd_copy_clean(det, sizeof det, us, f[i].e);
            snprintf(det + strlen(det), sizeof det - strlen(det), " for %s (known: %s)", lab + 7,
                     mft__rd_unit_list(kind));
            *rc = mft__rd_fail(d, line, i + 1, "unknown unit", det);
            return 1;
        }
    }
    return 1;
}

/* a units row under the header: every kept column's unit known */
static int mft__rd_units(mft_cal_data *d, const mft__rd_fld *f, int nf, const int *colmap, int ncols,
                         double *hunit, int line)
{
    int i;
    char det[120], lab[64];
    for (i = 0; i < nf && i < ncols; ++i) {
        int c = colmap[i], kind;
        double fac;
        if (c < 0) continue;
        kind = mft__rd_kind(c);
        fac = mft__rd_unit(f[i].s, f[i].e, kind);
        mft__rd_col_label(lab, sizeof lab, d, c);
        if (fac == 0.0) {
            mft__rd_copy_clean(det, sizeof det, f[i].s, f[i].e);
            snprintf(det + strlen(det), sizeof det - strlen(det), " for %s (known: %s)", lab + 7,
                     mft__rd_unit_list(kind));
            return mft__rd_fail(d, line, i + 1, "unknown unit", det);
        }
        if (f[i].s < f[i].e && kind >= 0) {
            if (hunit[i] != 1.0 && hunit[i] != fac)
                return mft__rd_fail(d, line, i + 1, "units row and header disagree", lab);
            hunit[i] = fac;
        }
    }
    return MFT_OK;
}

static int mft__rd_parse(mft_cal_data *d, const char *text, size_t len, const mft__rd_opts *o,
                         void *alloc_ctx)
{
    mft__rd_state st;
    mft__rd_fld f[MFT__RD_MAXF + 1];
    size_t i, pos = 0;
    int line = 0, state = 0, ncols = 0, colmap[MFT__RD_MAXF + 1], c, rc = MFT_OK, cur_trial = 0,
        cur_spec = 0, auto_trial = 0, cand_line = 0, spec_key = 0, has_spec_key = 0, mark_seen = 0,
        new_block = 0, after_hdr = 0;
    double hunit[MFT__RD_MAXF + 1], fac[MFT_CAL_COL_COUNT], last_t = 0.0, trial_t0 = 0.0;
    const char *hdr_s = NULL, *hdr_e = NULL, *uni_s = NULL, *uni_e = NULL; /* header and units row */
    int shift[MFT_CAL_COL_COUNT];
    unsigned seen = 0;
    char det[120], cand[48];
    /* state: 0 preamble, 1 after the header (units row possible), 2 data */
    memset(&st, 0, sizeof st);
    cand[0] = '\0';
    if (len >= 2 && (((unsigned char)text[0] == 0xFF && (unsigned char)text[1] == 0xFE) ||
                     ((unsigned char)text[0] == 0xFE && (unsigned char)text[1] == 0xFF)))
        return mft__rd_fail(d, 1, 0, "the file is UTF-16 text: save it as UTF-8 (or ASCII)", NULL);
    if (len >= 3 && (unsigned char)text[0] == 0xEF && (unsigned char)text[1] == 0xBB &&
        (unsigned char)text[2] == 0xBF)
        pos = 3;
    while (pos <= len && rc == MFT_OK) {
        size_t s = pos, e;
        const char *p, *q;
        const char *nl = len > s ? (const char *)memchr(text + s, '\n', len - s) : NULL;
        e = nl ? (size_t)(nl - text) : len;
        pos = e + 1;
        ++line;
        if (line > 100000000) { rc = mft__rd_fail(d, line, 0, "file too large (more than 1e8 lines)", NULL); break; }
        if (memchr(text + s, '\0', e - s)) { rc = mft__rd_fail(d, line, 0, "NUL byte in line", NULL); break; }
        p = text + s;
        q = text + e;
        mft__rd_trim(&p, &q);
        if (p == q) continue;
        if (*p == '#') {
            rc = mft__rd_key(d, line, p + 1, q, &seen, state == 2, &spec_key, &has_spec_key);
            continue;
        }
        if (state ? d->sep == '\t' : memchr(p, '\t', (size_t)(q - p)) != NULL) {
            /* a tab-separated line: a leading tab is an empty first field (a units row "\ts\tmm\tN") */
            const char *r = text + s;
            while (r < p && *r != '\t') ++r;
            p = r;
        }
        if (state == 0) {
            char sep = mft__rd_sep_of(p, q);
            int nf = mft__rd_split(p, q, sep, f, MFT__RD_MAXF), isnum = 1, isdata, mk;
            double x;
            if (nf < 0) { rc = mft__rd_fail(d, line, 0, "unterminated quote", NULL); break; }
            if (nf > 32) { rc = mft__rd_fail(d, line, 0, "more than 32 columns", NULL); break; }
            while (nf > 1 && f[nf - 1].s == f[nf - 1].e) --nf; /* empty fields a spreadsheet pads with */
            if (mft__rd_header(d, o, f, nf, colmap, hunit, line, &rc)) {
                if (rc) break;
                ncols = nf;
                d->sep = sep;
                d->header_line_ = line;
                hdr_s = p;
                hdr_e = q;
                state = 1;
                { /* every later line may be a data row: one block of the kept columns */
                    size_t rows = 1, nk = 0, at = pos;
                    const char *hit;
                    while (at < len && (hit = (const char *)memchr(text + at, '\n', len - at)) != NULL) {
                        ++rows;
                        at = (size_t)(hit - text) + 1;
                    }
                    for (c = 0; c < MFT_CAL_COL_COUNT; ++c) nk += (size_t)d->has[c];
                    if (rows > ((size_t)-1) / 16 / nk) { rc = MFT_ERR_NOMEM; break; }
                    st.block = (double *)MFT_MALLOC(sizeof(double) * nk * rows, alloc_ctx);
                    if (!st.block) { rc = MFT_ERR_NOMEM; break; }
                    st.rowcap = rows;
                    for (c = 0, nk = 0; c < MFT_CAL_COL_COUNT; ++c)
                        if (d->has[c]) st.cv[c] = st.block + rows * nk++;
                }
                continue;
            }
            if (rc) break;
            for (i = 0; i < (size_t)nf; ++i)
                if (mft__rd_field_num(f[i].s, f[i].e, sep != ',' || f[i].quoted, 0, &x, &mk)) isnum = 0;
            isdata = isnum && nf >= 2;
            if (isdata) {
                if (cand_line) {
                    size_t n;
                    snprintf(det, sizeof det, "found '%s'", cand);
                    n = strlen(det);
                    snprintf(det + n, sizeof det - n, "; name them with the columns option or the alias list");
                    rc = mft__rd_fail(d, cand_line, 0, "header must name the columns F and u", det);
                } else
                    rc = mft__rd_fail(d, line, 0, "data row before a header naming the columns F and u", NULL);
                break;
            }
            {
                const char *c2 = p;
                while (c2 < q && *c2 != ':') ++c2;
                if (c2 < q) { rc = mft__rd_preamble(d, line, p, q, &seen, &spec_key, &has_spec_key); continue; }
            }
            if (nf >= 2) { cand_line = line; mft__rd_copy_clean(cand, sizeof cand, p, q); }
            continue;
        }
        {
            int nf, tr, sp, anynum = 0, mk, si;
            double v[MFT_CAL_COL_COUNT], x;
            if (state == 2 && mft__rd_same(p, q, hdr_s, hdr_e)) { /* the header again: a new block */
                new_block = after_hdr = 1;
                continue;
            }
            if (state == 2 && after_hdr && mft__rd_same(p, q, uni_s, uni_e)) { after_hdr = 0; continue; }
            after_hdr = 0;
            nf = mft__rd_split(p, q, d->sep, f, MFT__RD_MAXF);
            if (nf < 0) { rc = mft__rd_fail(d, line, 0, "unterminated quote", NULL); break; }
            if (nf > MFT__RD_MAXF) { /* f[MFT__RD_MAXF] is not filled: never read it */
                rc = mft__rd_fail(d, line, 0, "more than 64 fields in a row", NULL);
                break;
            }
            while (nf > ncols && f[nf - 1].s == f[nf - 1].e) --nf; /* trailing separators */
            if (state == 1) {
                for (i = 0; i < (size_t)nf && i < (size_t)ncols; ++i) /* kept columns only */
                    if (colmap[i] >= 0 && !mft__rd_field_num(f[i].s, f[i].e, d->sep != ',' || f[i].quoted, 0, &x, &mk)) anynum = 1;
                if (!anynum) { /* a units row */
                    rc = mft__rd_units(d, f, nf, colmap, ncols, hunit, line);
                    uni_s = p;
                    uni_e = q;
                    state = 2;
                    continue;
                }
                state = 2;
            }
            if (mft__rd_key_line(f, nf)) { /* "Key: value" of a block's preamble */
                if ((rc = mft__rd_block_key(d, line, p, q, &spec_key, &has_spec_key, &new_block))) break;
                continue;
            }
            for (i = 0, anynum = 0; i < (size_t)nf && !anynum; ++i)
                anynum = !mft__rd_field_num(f[i].s, f[i].e, d->sep != ',' || f[i].quoted, 0, &x, &mk);
            if (!anynum) {
                char txt[40];
                mft__rd_copy_clean(txt, sizeof txt, p, q);
                rc = mft__rd_fail(d, line, 0, "text among the data rows (a footer? a block of rows starts with the "
                                  "header line again)", txt);
                break;
            }
            if (nf > ncols) {
                snprintf(det, sizeof det, "found %d, expected %d", nf, ncols);
                rc = mft__rd_fail(d, line, ncols + 1, "too many fields", det);
                break;
            }
            if (nf < ncols) {
                snprintf(det, sizeof det, "found %d, expected %d", nf, ncols);
                rc = mft__rd_fail(d, line, nf, "too few fields", det);
                break;
            }
            if (d->n == 0) { /* factors fixed by the header and units row */
                for (c = 0; c < MFT_CAL_COL_COUNT; ++c) fac[c] = o->sign[c];
                if (!o->sign_set && d->sign_key_ < 0) /* the file's own "sign:" key */
                    fac[MFT_CAL_COL_F] = fac[MFT_CAL_COL_U] = -1.0;
                for (i = 0; i < (size_t)ncols; ++i)
                    if (colmap[i] >= 0) fac[colmap[i]] *= hunit[i];
                for (c = 0; c < MFT_CAL_COL_COUNT; ++c) { /* powers of ten go into the reader */
                    static const double pw[7] = {1e-3, 1e-2, 1e-1, 1.0, 1e1, 1e2, 1e3};
                    int k;
                    d->unit_factor[c] = fac[c];
                    shift[c] = 0;
                    for (k = 0; k < 7; ++k)
                        if (fabs(fac[c]) == pw[k]) {
                            shift[c] = k - 3;
                            fac[c] = fac[c] < 0.0 ? -1.0 : 1.0;
                            break;
                        }
                }
            }
            for (c = 0; c < MFT_CAL_COL_COUNT; ++c) v[c] = 0.0;
            for (i = 0; i < (size_t)nf; ++i) {
                int cc = colmap[i], why;
                const char *what = NULL;
                if (cc < 0) continue;
                why = mft__rd_field_num(f[i].s, f[i].e, d->sep != ',' || f[i].quoted, shift[cc], &v[cc], &mk);
                if (why) what = why == 1 && f[i].s == f[i].e ? "empty field" : mft__rd_num_reason(why);
                else if (mk && mark_seen && mark_seen != mk)
                    what = mk == ',' ? "decimal comma in a file that uses decimal points"
                                     : "decimal point in a file that uses decimal commas";
                else {
                    if (mk) mark_seen = mk;
                    v[cc] *= fac[cc];
                    if (cc >= MFT_CAL_COL_T && !(fabs(v[cc]) <= MFT__RD_LIMIT)) what = "value out of range (|value| > 1e9)";
                    else if (cc < MFT_CAL_COL_T && (v[cc] != floor(v[cc]) || fabs(v[cc]) > 1e9)) what = "must be an integer";
                }
                if (what) {
                    char lab[64];
                    mft__rd_col_label(lab, sizeof lab, d, cc);
                    rc = mft__rd_fail(d, line, (int)i + 1, what, lab);
                    break;
                }
            }
            if (rc) break;
            if (!d->has[MFT_CAL_COL_SPECIMEN] && has_spec_key) v[MFT_CAL_COL_SPECIMEN] = spec_key;
            tr = (int)v[MFT_CAL_COL_TRIAL];
            sp = (int)v[MFT_CAL_COL_SPECIMEN];
            if (!d->has[MFT_CAL_COL_TRIAL]) { /* no trial column: a new trial per specimen, block or t restart */
                if (d->n > 0 && (sp != cur_spec || new_block || (d->has[MFT_CAL_COL_T] && v[MFT_CAL_COL_T] <= trial_t0)))
                    ++auto_trial;
                tr = auto_trial;
            }
            new_block = 0;
            if (d->n == 0 || tr != cur_trial || sp != cur_spec) { /* a trial is (specimen, trial number) */
                si = mft__rd_hash_find(&st.specs, sp);
                if (si >= 0 && mft__rd_hash_find_of(&st.trials, tr, st.tsp, si) >= 0) {
                    snprintf(det, sizeof det, "trial %d of specimen %d", tr, sp);
                    rc = mft__rd_fail(d, line, 0, "rows of a trial must be contiguous", det);
                    break;
                }
                if (si < 0) {
                    si = d->nspec;
                    if ((rc = mft__rd_grow((void **)&st.sid, &st.spcap, (size_t)d->nspec + 1, sizeof(int), alloc_ctx)) ||
                        (rc = mft__rd_hash_put(&st.specs, sp, si, alloc_ctx)))
                        break;
                    st.sid[d->nspec++] = sp;
                }
                {
                    size_t cap0 = st.trcap;
                    if ((rc = mft__rd_grow((void **)&st.ts, &st.trcap, (size_t)d->ntrial + 1, sizeof(int), alloc_ctx)))
                        break;
                    if (st.trcap != cap0) {
                        size_t c1 = cap0, c2 = cap0;
                        if ((rc = mft__rd_grow((void **)&st.tid, &c1, st.trcap, sizeof(int), alloc_ctx)) ||
                            (rc = mft__rd_grow((void **)&st.tsp, &c2, st.trcap, sizeof(int), alloc_ctx)))
                            break;
                    }
                }
                if ((rc = mft__rd_hash_put(&st.trials, tr, d->ntrial, alloc_ctx))) break;
                st.tid[d->ntrial] = tr;
                st.tsp[d->ntrial] = si;
                st.ts[d->ntrial] = d->n;
                d->ntrial++;
                cur_trial = tr;
                cur_spec = sp;
                trial_t0 = v[MFT_CAL_COL_T];
            } else if (d->has[MFT_CAL_COL_T] && !(v[MFT_CAL_COL_T] > last_t)) {
                char tdet[64];
                snprintf(tdet, sizeof tdet, "%.6g after %.6g s", v[MFT_CAL_COL_T], last_t);
                rc = mft__rd_fail(d, line, 0, "t must increase strictly within a trial", tdet);
                break;
            }
            last_t = v[MFT_CAL_COL_T];
            if ((size_t)d->n >= st.rowcap) { rc = mft__rd_fail(d, line, 0, "internal: row count", NULL); break; }
            if (d->n >= 2147483000) { rc = mft__rd_fail(d, line, 0, "too many rows", NULL); break; }
            for (c = 0; c < MFT_CAL_COL_COUNT; ++c)
                if (d->has[c]) st.cv[c][d->n] = v[c];
            d->n++;
        }
    }
    if (!rc && state == 0) {
        if (cand_line) {
            snprintf(det, sizeof det, "found '%s'", cand);
            rc = mft__rd_fail(d, cand_line, 0, "header must name the columns F and u", det);
        } else
            rc = mft__rd_fail(d, line, 0, "no header line naming the columns F and u (e.g. trial,specimen,t,F,u)", NULL);
    }
    if (!rc && d->n == 0) rc = mft__rd_fail(d, line, 0, "no data rows", NULL);
    if (!rc && o->setup) rc = mft__rd_setup(d, o->setup); /* checked already: cannot fail */
    d->decimal_comma = mark_seen == ',';
    d->spec_source = d->has[MFT_CAL_COL_SPECIMEN] ? MFT_CAL_SPEC_COLUMN
                   : has_spec_key ? MFT_CAL_SPEC_KEY : MFT_CAL_SPEC_NONE;
    if (!rc) rc = mft__rd_compact(d, &st, alloc_ctx);
    mft__rd_state_free(&st, alloc_ctx);
    if (rc == MFT_ERR_NOMEM && !d->msg[0]) snprintf(d->msg, sizeof d->msg, "out of memory at line %d", line);
    return rc;
}

MFT__DEF mft_result mft_cal_parse_ex(mft_cal_data *d, const char *text, size_t len,
                              const mft_cal_read_opts *ro, void *alloc_ctx)
{
    mft__rd_opts o;
    int rc;
    if (!d) return MFT_ERR_ARG;
    mft__rd_reset(d, alloc_ctx);
    if (!text && len) {
        snprintf(d->msg, sizeof d->msg, "text is NULL with len %lu", (unsigned long)len);
        return MFT_ERR_ARG;
    }
    if ((rc = mft__rd_opts_parse(d, ro, &o))) return (mft_result)(rc);
    d->nfiles = 1;
    rc = mft__rd_parse(d, text ? text : "", len, &o, alloc_ctx);
    return (mft_result)(rc ? mft__rd_failed(d, rc) : MFT_OK);
}

MFT__DEF mft_result mft_cal_parse(mft_cal_data *d, const char *text, size_t len, void *alloc_ctx)
{
    return (mft_result)(mft_cal_parse_ex(d, text, len, NULL, alloc_ctx));
}

/* whole file into a buffer, read in chunks (no size query: works on pipes
 * and fails cleanly on directories) */
static int mft__rd_slurp(mft_cal_data *d, const char *path, char **out, size_t *outlen, void *ctx)
{
    FILE *fp;
    char *buf = NULL;
    size_t cap = 0, n = 0;
    int rc = MFT_OK;
    errno = 0;
    fp = fopen(path, "rb");
    if (!fp) {
        snprintf(d->msg, sizeof d->msg, "cannot open %.100s: %s", path,
                 errno ? strerror(errno) : "unknown error");
        return MFT_ERR_IO;
    }
    for (;;) {
        size_t got;
        if (n + 65536 > cap && (rc = mft__rd_grow((void **)&buf, &cap, n + 65536, 1, ctx))) break;
        got = fread(buf + n, 1, cap - n, fp);
        n += got;
        if (got == 0) {
            if (ferror(fp)) {
                snprintf(d->msg, sizeof d->msg, "cannot read %.100s: %s", path,
                         errno == EISDIR ? "is a directory" : errno ? strerror(errno) : "read error");
                rc = MFT_ERR_IO;
            }
            break;
        }
    }
    fclose(fp);
    if (rc) {
        if (buf) MFT_FREE(buf, ctx);
        if (rc == MFT_ERR_NOMEM) snprintf(d->msg, sizeof d->msg, "out of memory reading %.100s", path);
        return rc;
    }
    *out = buf;
    *outlen = n;
    return MFT_OK;
}

MFT__DEF mft_result mft_cal_load_ex(mft_cal_data *d, const char *path, const mft_cal_read_opts *ro,
                             void *alloc_ctx)
{
    char *buf = NULL;
    size_t n = 0;
    int rc;
    mft__rd_opts o;
    if (!d) return MFT_ERR_ARG;
    mft__rd_reset(d, alloc_ctx);
    if (!path) { snprintf(d->msg, sizeof d->msg, "path is NULL"); return MFT_ERR_ARG; }
    if ((rc = mft__rd_opts_parse(d, ro, &o))) return (mft_result)(rc);
    if ((rc = mft__rd_slurp(d, path, &buf, &n, alloc_ctx))) return (mft_result)(rc);
    d->nfiles = 1;
    rc = mft__rd_parse(d, buf ? buf : "", n, &o, alloc_ctx);
    if (buf) MFT_FREE(buf, alloc_ctx);
    return (mft_result)(rc ? mft__rd_failed(d, rc) : MFT_OK);
}

MFT__DEF mft_result mft_cal_load(mft_cal_data *d, const char *path, void *alloc_ctx)
{
    return (mft_result)(mft_cal_load_ex(d, path, NULL, alloc_ctx));
}

/* merge the set-up of file b (index k) into a; 0 or an error on a */
static int mft__rd_merge_keys(mft_cal_data *a, unsigned *aseen, const mft_cal_data *b, int k)
{
    int i;
    char det[120];
    for (i = 0; i < 9; ++i) {
        int bset = b->key_line_[i] > 0, differ = 0;
        if (!bset) continue;
        if (!(*aseen & (1u << i))) {
            *aseen |= 1u << i;
            switch (i) {
            case 0: a->structure = b->structure; break;
            case 1: a->folds = b->folds; break;
            case 2: a->modules = b->modules; break;
            case 3: a->R = b->R; break;
            case 4: a->l = b->l; break;
            case 5: a->beta_deg = b->beta_deg; break;
            case 6: a->control = b->control; break;
            case 7: a->gravity = b->gravity; break;
            default: a->noise_sd = b->noise_sd; break;
            }
            continue;
        }
        switch (i) {
        case 0: differ = a->structure != b->structure; break;
        case 1: differ = a->folds != b->folds; break;
        case 2: differ = a->modules != b->modules; break;
        case 3: differ = a->R != b->R; break;
        case 4: differ = a->l != b->l; break;
        case 5: differ = a->beta_deg != b->beta_deg; break;
        case 6: differ = a->control != b->control; break;
        case 7: differ = a->gravity != b->gravity; break;
        default: differ = a->noise_sd != b->noise_sd; break;
        }
        if (differ) {
            snprintf(det, sizeof det, "%s differs from an earlier file", mft__rd_keys[i]);
            a->err_file = k;
            return mft__rd_fail(a, b->key_line_[i], 0, "set-up key disagrees between files", det);
        }
    }
    return MFT_OK;
}

MFT__DEF mft_result mft_cal_load_files(mft_cal_data *d, int nfiles, const char *const *paths,
                                const mft_cal_read_opts *ro, void *alloc_ctx)
{
    mft_cal_data *part;
    mft__rd_hash specs;
    size_t nrow = 0, ntr = 0, nd = 0, off;
    int k, c, rc = MFT_OK, nsp = 0;
    unsigned aseen = 0;
    double *dm;
    int *im;
    if (!d) return MFT_ERR_ARG;
    mft__rd_reset(d, alloc_ctx);
    if (nfiles < 1 || nfiles > 1000000 || !paths) {
        snprintf(d->msg, sizeof d->msg, "nfiles must be in 1..1e6 and paths not NULL (nfiles %d)", nfiles);
        return MFT_ERR_ARG;
    }
    if (nfiles == 1) {
        rc = mft_cal_load_ex(d, paths[0], ro, alloc_ctx);
        if (rc) d->err_file = 0;
        return (mft_result)(rc);
    }
    part = (mft_cal_data *)MFT_MALLOC(sizeof(mft_cal_data) * (size_t)nfiles, alloc_ctx);
    if (!part) { snprintf(d->msg, sizeof d->msg, "out of memory"); return MFT_ERR_NOMEM; }
    memset(part, 0, sizeof(mft_cal_data) * (size_t)nfiles);
    memset(&specs, 0, sizeof specs);
    for (k = 0; k < nfiles; ++k) {
        rc = mft_cal_load_ex(&part[k], paths[k], ro, alloc_ctx);
        if (rc) {
            d->err_line = part[k].err_line;
            d->err_field = part[k].err_field;
            memcpy(d->msg, part[k].msg, sizeof d->msg);
            d->err_file = k;
            break;
        }
    }
    if (!rc) {
        for (k = 0; k < nfiles && !rc; ++k) {
            const mft_cal_data *b = &part[k];
            rc = mft__rd_merge_keys(d, &aseen, b, k);
            for (c = MFT_CAL_COL_T; c < MFT_CAL_COL_COUNT && !rc; ++c)
                if (b->has[c] != part[0].has[c]) {
                    char det[80];
                    snprintf(det, sizeof det, "column %s %s", mft__rd_colnames[c],
                             b->has[c] ? "is not in the first file" : "is missing (the first file has it)");
                    d->err_file = k;
                    rc = mft__rd_fail(d, b->header_line_, 0, "files hold different columns", det);
                }
            nrow += (size_t)b->n;
            ntr += (size_t)b->ntrial;
            if (nrow > 2147483000u) { d->err_file = k; rc = mft__rd_fail(d, 1, 0, "too many rows in all", NULL); }
        }
    }
    if (rc) {
        for (c = 0; c < nfiles; ++c) mft_cal_data_free(&part[c]);
        MFT_FREE(part, alloc_ctx);
        return (mft_result)(mft__rd_failed(d, rc));
    }
    for (c = 0; c < MFT_CAL_COL_COUNT; ++c) {
        for (k = 0; k < nfiles; ++k) d->has[c] |= part[k].has[c];
        d->unit_factor[c] = part[0].unit_factor[c];
        memcpy(d->colname[c], part[0].colname[c], sizeof d->colname[0]);
    }
    d->has[MFT_CAL_COL_SPECIMEN] = 1;
    d->has[MFT_CAL_COL_TRIAL] = 1;
    for (c = 0; c < MFT_CAL_COL_COUNT; ++c)
        if (d->has[c]) nd += nrow;
    /* specimen ids: column or key of the file, else its number 1..nfiles */
    dm = (double *)MFT_MALLOC(sizeof(double) * (nd ? nd : 1), alloc_ctx);
    im = (int *)MFT_MALLOC(sizeof(int) * (4 * ntr + 1 + ntr), alloc_ctx);
    if (!dm || !im) {
        if (dm) MFT_FREE(dm, alloc_ctx);
        if (im) MFT_FREE(im, alloc_ctx);
        for (k = 0; k < nfiles; ++k) mft_cal_data_free(&part[k]);
        MFT_FREE(part, alloc_ctx);
        snprintf(d->msg, sizeof d->msg, "out of memory");
        return (mft_result)(mft__rd_failed(d, MFT_ERR_NOMEM));
    }
    d->ntrial = (int)ntr;
    d->n = (int)nrow;
    d->trial_start = im;
    d->trial_id = im + ntr + 1;
    d->trial_spec = im + 2 * ntr + 1;
    d->trial_stepwise = im + 3 * ntr + 1;
    d->spec_id = im + 4 * ntr + 1;
    off = 0;
    for (c = 0; c < MFT_CAL_COL_COUNT; ++c) {
        d->col[c] = NULL;
        if (d->has[c]) { d->col[c] = dm + off; off += nrow; }
    }
    {
        size_t row = 0, tr = 0;
        for (k = 0; k < nfiles && !rc; ++k) {
            const mft_cal_data *b = &part[k];
            int t, r;
            for (t = 0; t < b->ntrial && !rc; ++t) {
                int sid = b->spec_source == MFT_CAL_SPEC_NONE ? k + 1 : b->spec_id[b->trial_spec[t]];
                int si = mft__rd_hash_find(&specs, sid);
                if (si < 0) {
                    si = nsp;
                    if ((rc = mft__rd_hash_put(&specs, sid, si, alloc_ctx))) break;
                    d->spec_id[nsp++] = sid;
                }
                d->trial_start[tr] = (int)row + b->trial_start[t];
                d->trial_id[tr] = b->trial_id[t];
                d->trial_spec[tr] = si;
                d->trial_stepwise[tr] = b->trial_stepwise[t]; /* the file's own command key */
                for (r = b->trial_start[t]; r < b->trial_start[t + 1]; ++r) {
                    d->col[MFT_CAL_COL_TRIAL][row + (size_t)r] = b->trial_id[t];
                    d->col[MFT_CAL_COL_SPECIMEN][row + (size_t)r] = sid;
                }
                ++tr;
            }
            for (c = MFT_CAL_COL_T; c < MFT_CAL_COL_COUNT; ++c)
                if (d->has[c]) memcpy(d->col[c] + row, b->col[c], sizeof(double) * (size_t)b->n);
            row += (size_t)b->n;
            if (b->sep != ',') d->sep = b->sep;
            d->decimal_comma |= b->decimal_comma;
            d->nignored += b->nignored;
            {
                int j;
                for (j = 0; j < b->nignored && j < MFT_CAL_MAX_IGNORED; ++j) {
                    int at = d->nignored - b->nignored + j;
                    if (at < MFT_CAL_MAX_IGNORED) memcpy(d->ignored[at], b->ignored[j], sizeof d->ignored[0]);
                }
            }
        }
        d->trial_start[ntr] = (int)nrow;
    }
    d->nspec = nsp;
    d->mem_d = dm;
    d->mem_i = im;
    d->nfiles = nfiles;
    d->spec_source = MFT_CAL_SPEC_FILE;
    for (k = 0; k < nfiles; ++k) mft_cal_data_free(&part[k]);
    MFT_FREE(part, alloc_ctx);
    if (specs.kv) MFT_FREE(specs.kv, alloc_ctx);
    if (rc) { snprintf(d->msg, sizeof d->msg, "out of memory"); return (mft_result)(mft__rd_failed(d, rc)); }
    return MFT_OK;
}

/* ---- >>calibration-cft : the Circular Folded Tube forward model --------- */
/* Root of h(w) = S f(w - w0) + A (w - wn) - rhs, w >= 0, found by marching
 * from wn in the direction of -h(wn) segment by segment: the first root met
 * is the equilibrium on the current branch, or, when the branch ends, on the
 * next one (a snap). Contact clamps at w = 0. *ok = 0 if no root exists. */
/* f(x) and its segment, as mft_law_force and mft_law_segment give them
 * (the law is checked once per simulation) */
static inline double mft__cft_f(const mft_law *law, double x, int *seg)
{
    int j = 0;
    while (j + 1 < law->nseg && x >= law->brk[j]) ++j;
    *seg = j;
    return j == 0 ? law->k[0] * x : law->fb[j - 1] + law->k[j] * (x - law->brk[j - 1]);
}

static double mft__cft_fold_solve(const mft_law *law, double S, double w0, double A,
                                  double wn, double rhs, int *ok)
{
    int j, nseg = law->nseg;
    double x = wn, hx = S * mft__cft_f(law, wn - w0, &j) - rhs;
    if (hx == 0.0) return x;
    if (hx < 0.0) {
        for (;;) {
            double s = S * law->k[j] + A;
            double xe = j + 1 < nseg ? w0 + law->brk[j] : HUGE_VAL;
            if (s > 0.0) {
                double xr = x - hx / s;
                if (xr < xe) return xr;
            }
            if (j + 1 >= nseg) { *ok = 0; return x; }
            hx += s * (xe - x);
            x = xe;
            ++j;
            if (hx >= 0.0) return x;
        }
    }
    if (j > 0 && x - w0 <= law->brk[j - 1]) --j;
    for (;;) {
        double s = S * law->k[j] + A;
        double xl = j > 0 ? w0 + law->brk[j - 1] : -HUGE_VAL;
        if (s > 0.0) {
            double xr = x - hx / s;
            if (xr > xl) return xr > 0.0 ? xr : 0.0;
        }
        if (xl <= 0.0) return 0.0; /* contact */
        hx -= s * (x - xl);
        x = xl;
        --j;
        if (hx <= 0.0) return x;
    }
}

#define MFT__CFT_LVL 16 /* step lengths cached: adapt depth + 1 (<= 13), and slot 15 for dt = 1 */
typedef struct mft__cft_env {
    const mft_law *law;
    double S, c, Ff, w0, kv, tau;
    int ok;
    /* the step coefficients of each step length in use, by level (a step
     * of the adapt at depth d has level d + 1, its half steps level d) */
    double cdt[MFT__CFT_LVL], cA[MFT__CFT_LVL], crel[MFT__CFT_LVL];
} mft__cft_env;

static void mft__cft_env_reset(mft__cft_env *E)
{
    int l;
    for (l = 0; l < MFT__CFT_LVL; ++l) E->cdt[l] = 0.0; /* no step has dt = 0 */
}

/* one implicit-Euler step of length dt (level lvl) under the fold load Fi
 * (out may be in) */
static void mft__cft_step(mft__cft_env *E, const double in[3], double dt, int lvl, double Fi, double out[3])
{
    double fe = in[2], wn = in[0], qn = in[1], rel, A, w;
    if (E->cdt[lvl] != dt) {
        E->cdt[lvl] = dt;
        E->crel[lvl] = E->kv > 0.0 ? 1.0 / (1.0 + dt / E->tau) : 0.0;
        E->cA[lvl] = E->c / dt + E->S * E->kv * E->crel[lvl];
    }
    rel = E->crel[lvl];
    A = E->cA[lvl];
    if (E->Ff > 0.0) {
        if (fe < Fi - E->Ff) fe = Fi - E->Ff;
        if (fe > Fi + E->Ff) fe = Fi + E->Ff;
    } else fe = Fi;
    w = mft__cft_fold_solve(E->law, E->S, E->w0, A, wn, fe - qn * rel, &E->ok);
    out[0] = w;
    out[1] = (qn + E->S * E->kv * (w - wn)) * rel;
    out[2] = fe;
}

/* step doubling over dt while the fold load ramps from Fa to Fi (implicit
 * Euler: each step takes the load at its end): accept the two half steps
 * when they agree with the full step to tol, else split (at most 2^depth
 * substeps per sample) */
static void mft__cft_adapt(mft__cft_env *E, double st[3], double dt, double Fa, double Fi, int depth, double tol,
                           const double *full_in)
{
    /* full_in is read in place: a copy would load it as a pair, which the
     * three single stores that wrote it cannot forward (a stall) */
    double fb[3], half[3], two[3], Fm = 0.5 * (Fa + Fi);
    const double *full = full_in;
    if (!full) { mft__cft_step(E, st, dt, depth + 1, Fi, fb); full = fb; }
    if (fabs(full[0] - st[0]) <= 1e-3 * tol && fabs(full[1] - st[1]) <= 1e-3 * tol * E->S * E->kv) {
        st[0] = full[0]; st[1] = full[1]; st[2] = full[2]; /* at rest */
        return;
    }
    mft__cft_step(E, st, 0.5 * dt, depth, Fm, half);
    mft__cft_step(E, half, 0.5 * dt, depth, Fi, two);
    if (depth <= 0 || fabs(full[0] - two[0]) <= tol) {
        st[0] = two[0]; st[1] = two[1]; st[2] = two[2];
        return;
    }
    mft__cft_adapt(E, st, 0.5 * dt, Fa, Fm, depth - 1, tol, half); /* its full step is `half` */
    mft__cft_adapt(E, st, 0.5 * dt, Fm, Fi, depth - 1, tol, NULL);
}

/* quasi-static state of the folds at the first sample under the fold loads
 * Fi = F + W (n - j): the first start_open folds are started on the open
 * branch (they stay there if it exists at that load), the others closed */
/* Q: E without rate effects (the quasi-static start); its steps use the one
 * level below */
static void mft__cft_quasi(const mft__cft_env *E, mft__cft_env *Q)
{
    Q->law = E->law;
    Q->S = E->S;
    Q->c = 0.0;
    Q->Ff = E->Ff;
    Q->w0 = E->w0;
    Q->kv = 0.0;
    Q->tau = E->tau;
    Q->ok = 1;
    Q->cdt[MFT__CFT_LVL - 1] = 0.0;
}

static void mft__cft_start(mft__cft_env *E, const mft_cft_model *m, double F0, double W,
                           double st[][3])
{
    mft__cft_env Q;
    int j, nf = m->folds;
    double wopen = E->w0 + (m->law.nseg > 1 ? m->law.brk[m->law.nseg - 2] : 0.0);
    mft__cft_quasi(E, &Q);
    for (j = 0; j < nf; ++j) {
        double z[3];
        z[0] = j < m->start_open ? (wopen > 0.0 ? wopen : 0.0) : 0.0;
        z[1] = 0.0;
        z[2] = 0.0;
        mft__cft_step(&Q, z, 1.0, MFT__CFT_LVL - 1, F0 + W * (double)(nf - j), st[j]);
    }
    E->ok &= Q.ok;
}

/* Displacement control. The crosshead position x is prescribed; the folds
 * and the series spring C carry one force F (fold j: F + W (n - j)). In one
 * implicit step every fold obeys G_j(w_j) = F with the piecewise-linear
 *   G_j(w) = S f(w - w0) + A (w - wn_j) + q_j rel - W (n - j),
 * slope g = S k + A on each law segment, and sum_j w_j + C F + d0 = x.
 * Within fixed segments the equations are linear: the state moves along
 * them (mft__cft_dc_march) until a fold reaches a breakpoint or contact,
 * where it changes segment. The chain is stable when no fold has g < 0 and
 * C + sum 1/g > 0, or one fold has g < 0 and C + sum 1/g < 0 (the stiffer
 * rest of the chain holds it on its negative-stiffness segment); otherwise
 * that fold snaps, at the present force, to the next segment with g > 0 in
 * its direction of motion. */
typedef struct mft__cft_dc {
    mft__cft_env *E;
    int nf;
    double A, rel, C, d0, F, Ff;
    double w[MFT_CAL_MAX_FOLDS], wn[MFT_CAL_MAX_FOLDS], qr[MFT_CAL_MAX_FOLDS], Wg[MFT_CAL_MAX_FOLDS];
    double fr[MFT_CAL_MAX_FOLDS];  /* friction of a sliding fold: +Ff opening, -Ff closing, 0 stuck */
    int seg[MFT_CAL_MAX_FOLDS], dir[MFT_CAL_MAX_FOLDS]; /* seg -1: contact at w = 0 */
    int stk[MFT_CAL_MAX_FOLDS];    /* 1: stuck by friction (w_j held) */
    /* each law segment's slope g = S k + A and 1/g, for the A of gA
     * (mft__cft_dc_slopes; A changes only with the step length) */
    double gs[MFT_LAW_MAX_SEG], rg[MFT_LAW_MAX_SEG], gA;
    int gset;
} mft__cft_dc;

/* the force that holds fold j at w: a sliding fold's friction included */
static inline double mft__cft_dc_G(const mft__cft_dc *D, int j, double w)
{
    int s;
    return D->E->S * mft__cft_f(D->E->law, w - D->E->w0, &s) + D->A * (w - D->wn[j]) + D->qr[j] - D->Wg[j] + D->fr[j];
}

/* fold j starts to slide in direction s (+1 opening, -1 closing) */
static void mft__cft_dc_slide(mft__cft_dc *D, int j, int s)
{
    D->stk[j] = 0;
    D->fr[j] = s > 0 ? D->Ff : -D->Ff;
    D->dir[j] = s;
}

/* no fold sliding and a rigid machine (C = 0): the force jumps to the
 * first threshold in the direction of travel num: a fold in contact is
 * released at G_j(0), a stuck fold slides at G_j(w_j) +- Ff. Returns 1 if
 * a fold was set moving, 0 if the step is done. With friction a travel
 * within roundoff of x is none (else two stuck folds could trade the
 * sliding at each step of a hold, the force jumping by 2 Ff each time). */
static int mft__cft_dc_rigid(mft__cft_dc *D, double num, double x)
{
    const mft_law *L = D->E->law;
    double up = HUGE_VAL, dn = -HUGE_VAL, stop = HUGE_VAL;
    int j, ju = -1, jd = -1;
    for (j = 0; j < D->nf; ++j) {
        double g;
        if (D->seg[j] >= 0 && !D->stk[j]) continue;
        g = D->seg[j] < 0 ? mft__cft_dc_G(D, j, 0.0) : mft__cft_dc_G(D, j, D->w[j]) + D->Ff;
        if (g < up) { up = g; ju = j; }
        if (D->seg[j] < 0 || !(D->w[j] > 0.0)) { /* on the stop (a stuck fold at w = 0 too) */
            g -= (D->seg[j] < 0 ? D->fr[j] : D->Ff) + D->Ff;
            if (g < stop) stop = g;
        } else if (g - 2.0 * D->Ff > dn) { dn = g - 2.0 * D->Ff; jd = j; }
    }
    if (D->Ff > 0.0 && fabs(num) <= 1e-12 * (1.0 + fabs(x))) return 0;
    if (num > 0.0) {
        D->F = up;
        if (D->seg[ju] < 0) { D->seg[ju] = mft_law_segment(L, -D->E->w0); D->dir[ju] = 1; }
        else mft__cft_dc_slide(D, ju, 1);
        return 1;
    }
    if (num < 0.0 && jd >= 0) { D->F = dn; mft__cft_dc_slide(D, jd, -1); return 1; }
    /* the crosshead driven past full contact: the contact takes a
     * stiffness of 1000 S k1 per fold (a steep, finite compressive force
     * instead of none) */
    if (num < 0.0) D->F = stop + num * 1e3 * D->E->S * L->k[0] / D->nf;
    return 0;
}

static void mft__cft_dc_slopes(mft__cft_dc *D)
{
    int s;
    if (D->gset && D->gA == D->A) return;
    for (s = 0; s < D->E->law->nseg; ++s) {
        double g = D->E->S * D->E->law->k[s] + D->A;
        D->gs[s] = fabs(g) > 1e-300 ? g : 1e-300;
        D->rg[s] = 1.0 / D->gs[s];
    }
    D->gA = D->A;
    D->gset = 1;
}

/* the segment index of the law holding opening w (j - 1 at an exact lower
 * breakpoint when coming from below is the caller's business) */
static int mft__cft_dc_seg_at(const mft__cft_dc *D, int j)
{
    if (D->w[j] <= 0.0 && mft__cft_dc_G(D, j, 0.0) > D->F) return -1;
    return mft_law_segment(D->E->law, D->w[j] - D->E->w0);
}

/* snap fold j at the present force to the first segment with g > 0 in the
 * direction dir; returns 0 if there is none. With friction the fold is put
 * at that segment's entry (its breakpoint) and the march takes it on from
 * there with the force the crosshead leaves: each fold of a snap keeps its
 * direction (docs/CALIBRATION.md §2); without friction both reach the same
 * equilibrium. */
static int mft__cft_dc_snap(mft__cft_dc *D, int j)
{
    const mft_law *L = D->E->law;
    double w0 = D->E->w0, S = D->E->S;
    int s, ns = L->nseg;
    if (D->dir[j] >= 0) {
        for (s = D->seg[j] + 1; s < ns; ++s) {
            double lo = w0 + L->brk[s - 1], g = S * L->k[s] + D->A, hi = s + 1 < ns ? w0 + L->brk[s] : HUGE_VAL, w;
            if (!(g > 0.0)) continue;
            w = D->Ff > 0.0 ? lo : lo + (D->F - mft__cft_dc_G(D, j, lo)) / g;
            if (w >= lo && w < hi) { D->w[j] = w; D->seg[j] = s; return 1; }
        }
        return 0;
    }
    for (s = D->seg[j] - 1; s >= 0; --s) {
        double hi = w0 + L->brk[s], g = S * L->k[s] + D->A, lo = s > 0 ? w0 + L->brk[s - 1] : -HUGE_VAL, w;
        if (!(g > 0.0)) continue;
        if (hi <= 0.0) break;
        w = hi + (D->F - mft__cft_dc_G(D, j, hi)) / g;
        if (D->Ff > 0.0) { D->w[j] = hi; D->seg[j] = s; return 1; }
        if (w < hi && w >= lo) {
            if (w <= 0.0) { D->w[j] = 0.0; D->seg[j] = -1; } else { D->w[j] = w; D->seg[j] = s; }
            return 1;
        }
    }
    D->w[j] = 0.0; /* into contact */
    D->seg[j] = -1;
    return 1;
}

/* friction, a sliding fold on a segment with g < 0 and the chain unstable
 * with every sliding fold free: the fold furthest into its segment in its
 * sliding direction s leads (ties: the lowest index); its motion moves F
 * against s, so every other fold sliding in direction s sticks (one with
 * g > 0 would reverse; one with g < 0 could follow, but the uniform path is
 * unstable in the limit of a small viscosity, docs/CALIBRATION.md §2).
 * Returns the number of folds stuck (0: the chain snaps as without
 * friction). */
static int mft__cft_dc_localise(mft__cft_dc *D)
{
    const mft_law *L = D->E->law;
    double w0 = D->E->w0, best = -HUGE_VAL;
    int j, lead = -1, nst = 0;
    for (j = 0; j < D->nf; ++j) {
        int s = D->seg[j];
        double a;
        if (s < 0 || D->stk[j] || !(D->gs[s] < 0.0)) continue;
        a = D->fr[j] > 0.0 ? D->w[j] - (s > 0 ? w0 + L->brk[s - 1] : 0.0)
                           : (s + 1 < L->nseg ? w0 + L->brk[s] : HUGE_VAL) - D->w[j];
        if (a > best) { best = a; lead = j; }
    }
    if (lead < 0) return 0;
    for (j = 0; j < D->nf; ++j)
        if (j != lead && D->seg[j] >= 0 && !D->stk[j] && D->fr[j] * D->fr[lead] > 0.0) {
            D->stk[j] = 1;
            D->fr[j] = 0.0;
            ++nst;
        }
    return nst;
}

/* a fold at distance n from its next breakpoint, moving d != 0 per unit of
 * the step: the fraction l = n / d (0 if negative) becomes the earliest
 * event if below *lam (returns 1). The division is skipped where n lies
 * beyond the rounded product *lam d: the exact n / d then exceeds *lam, so
 * its rounding cannot fall below it (the same outcome, bit for bit). */
static int mft__cft_dc_sooner(double n, double d, double *lam)
{
    double p = *lam * d, l;
    if (d > 0.0 ? n > p : n < p) return 0;
    l = n / d;
    if (l < 0.0) l = 0.0;
    if (l < *lam) { *lam = l; return 1; }
    return 0;
}

/* move the chain to the crosshead position x; MFT_OK or a failure code.
 * Folds stuck by friction carry no motion (like contact) and slide when
 * the force reaches G_j(w_j) +- Ff in the direction of dF; a sliding fold
 * whose move would reverse it sticks instead (docs/CALIBRATION.md §2). */
static int mft__cft_dc_march(mft__cft_dc *D, double xend)
{
    const mft_law *L = D->E->law;
    double w0 = D->E->w0, x = xend;
    int it, j, nf = D->nf, maxev = 32 + 8 * nf * L->nseg, fresh = -1, held = 0;
    if (D->Ff > 0.0) maxev += 8 * nf;
    mft__cft_dc_slopes(D);
    for (it = 0; it < maxev; ++it) {
        double Ct = D->C, num, sumw = 0.0, dF, lam = 1.0, dw[MFT_CAL_MAX_FOLDS], mj[MFT_CAL_MAX_FOLDS], gj[MFT_CAL_MAX_FOLDS];
        int nneg = 0, neg = -1, ev = -1, kind = 0, rev = -1;
        for (j = 0; j < nf; ++j) sumw += D->w[j];
        num = x - (sumw + D->C * D->F + D->d0);
        for (j = 0; j < nf; ++j) {
            double g;
            if (D->seg[j] < 0 || D->stk[j]) continue;
            g = gj[j] = D->gs[D->seg[j]];
            mj[j] = mft__cft_dc_G(D, j, D->w[j]) - D->F; /* the fold's remaining imbalance */
            Ct += D->rg[D->seg[j]];
            num += mj[j] / g;
            if (g < 0.0) { ++nneg; neg = j; }
        }
        if (!((nneg == 0 && Ct > 0.0) || (nneg == 1 && Ct < 0.0))) {
            if (nneg == 0) { /* no fold sliding, rigid machine */
                if (mft__cft_dc_rigid(D, num, x)) continue;
                if (held) { x = xend; held = 0; continue; }
                return MFT_OK;
            }
            if (D->Ff > 0.0 && mft__cft_dc_localise(D)) continue;
            if (D->Ff > 0.0 && !held) { /* the snap settles where the crosshead is now */
                x = sumw + D->C * D->F + D->d0;
                held = 1;
            }
            if (D->Ff > 0.0) D->fr[neg] = D->dir[neg] >= 0 ? D->Ff : -D->Ff;
            if (!mft__cft_dc_snap(D, neg)) return MFT_ERR_LAW_UNSTABLE;
            continue;
        }
        dF = num / Ct;
        for (j = 0; j < nf; ++j) {
            double b, l;
            dw[j] = 0.0;
            if (D->seg[j] < 0) { /* contact: released when F reaches G_j(0) */
                double g0 = mft__cft_dc_G(D, j, 0.0);
                if (dF > 0.0 && D->F + dF > g0) {
                    l = (g0 - D->F) / dF;
                    if (l < 0.0) l = 0.0;
                    if (l < lam) { lam = l; ev = j; kind = 3; }
                }
                continue;
            }
            if (D->stk[j]) { /* stuck: slides when F reaches G_j(w_j) +- Ff */
                double g0 = mft__cft_dc_G(D, j, D->w[j]);
                if (dF > 0.0 || (dF < 0.0 && D->w[j] > 0.0)) {
                    l = (g0 + (dF > 0.0 ? D->Ff : -D->Ff) - D->F) / dF;
                    if (l < 0.0) l = 0.0;
                    if (l < lam) { lam = l; ev = j; kind = dF > 0.0 ? 5 : 6; }
                }
                continue;
            }
            dw[j] = (dF - mj[j]) / gj[j];
            if (D->Ff > 0.0 && dw[j] * D->fr[j] < 0.0 && j != fresh && rev < 0) rev = j;
            if (dw[j] > 0.0 && D->seg[j] + 1 < L->nseg) {
                b = w0 + L->brk[D->seg[j]];
                if (mft__cft_dc_sooner(b - D->w[j], dw[j], &lam)) { ev = j; kind = 1; }
            } else if (dw[j] < 0.0) {
                double lo = D->seg[j] > 0 ? w0 + L->brk[D->seg[j] - 1] : -HUGE_VAL;
                int k2 = 2;
                b = lo;
                if (!(lo > 0.0)) { b = 0.0; k2 = 4; }
                if (mft__cft_dc_sooner(b - D->w[j], dw[j], &lam)) { ev = j; kind = k2; }
            }
        }
        if (rev >= 0) { /* a sliding fold that would reverse sticks */
            D->stk[rev] = 1;
            D->fr[rev] = 0.0;
            fresh = -1;
            continue;
        }
        D->F += lam * dF;
        for (j = 0; j < nf; ++j) {
            D->w[j] += lam * dw[j];
            if (dw[j] > 0.0) D->dir[j] = 1;
            else if (dw[j] < 0.0) D->dir[j] = -1;
        }
        if (ev < 0) {
            if (held) { x = xend; held = 0; continue; }
            return MFT_OK;
        }
        fresh = kind >= 5 ? ev : -1;
        if (kind == 1) { D->w[ev] = w0 + L->brk[D->seg[ev]]; D->seg[ev]++; }
        else if (kind == 2) { D->seg[ev]--; D->w[ev] = w0 + L->brk[D->seg[ev]]; }
        else if (kind == 4) { D->w[ev] = 0.0; D->seg[ev] = -1; D->fr[ev] = D->Ff; }
        else if (kind == 3) { D->w[ev] = 0.0; D->seg[ev] = mft_law_segment(L, -w0); D->dir[ev] = 1; }
        else mft__cft_dc_slide(D, ev, kind == 5 ? 1 : -1);
    }
    return MFT_ERR_NOT_CONVERGED;
}

/* The seed of the fold-to-fold imperfection under displacement control
 * with a rate effect, relative to the snap force Lc |f(l1)|: fold j
 * carries MFT__CFT_SEED Lc |f(l1)| (n - j) more load (the pattern of a
 * weight, fold 0 ahead). With creep or damping identical folds can cross
 * the spinodal together, stable at each instant but not over time
 * (CALIBRATION.md section 2, the symmetric branch under creep): the seed
 * lets one fold pull ahead at the rate the rate effect sets, where exactly
 * identical folds never would. 1e-12: the smallest seed that stays four
 * decades above rounding (so the parting does not depend on it), far below
 * any real imperfection. Without a rate effect no seed is needed: the
 * symmetric state is unstable at once and the first fold by index reaching
 * a breakpoint goes alone (mft__cft_dc_march takes the events in order). */
#define MFT__CFT_SEED 1e-12

/* the chain at rest at F = 0 in the fold states st (mft__cft_start) */
static void mft__cft_dc_init(mft__cft_dc *D, mft__cft_env *E, int nf, double st[][3], double W, double C, double d0)
{
    int j;
    double seed = E->law->nseg > 1 && (E->c > 0.0 || E->kv > 0.0) ? MFT__CFT_SEED * E->S * fabs(E->law->fb[0]) : 0.0;
    D->E = E;
    D->nf = nf;
    D->A = D->rel = 0.0;
    D->C = C;
    D->d0 = d0;
    D->Ff = E->Ff;
    D->F = 0.0;
    D->gset = 0;
    for (j = 0; j < nf; ++j) {
        D->w[j] = D->wn[j] = st[j][0];
        D->qr[j] = D->fr[j] = 0.0;
        D->Wg[j] = (W + seed) * (double)(nf - j);
        D->dir[j] = 1;
        D->stk[j] = D->Ff > 0.0; /* at rest: friction holds every fold */
        D->seg[j] = mft__cft_dc_seg_at(D, j);
        if (D->seg[j] < 0) D->stk[j] = 0, D->fr[j] = D->Ff;
    }
}

/* 1 if the command in changes between samples i - 1 and i while it holds
 * its level before (i - 2) and after (i + 1): a step just after sample
 * i - 1 (a stepwise command), not a ramp */
static int mft__cft_is_step(const double *in, int n, int i)
{
    return i > 0 && in[i] != in[i - 1] && (i < 2 || in[i - 1] == in[i - 2]) && (i + 1 >= n || in[i + 1] == in[i]);
}

static double mft__cal_select_k(double *v, int n, int k);

/* Friction under displacement control: the crosshead record read as the
 * command plus white sensor noise. A chain whose folds all stick behind a
 * rigid machine turns any reversal of x into a force step of 2 Ff, so a
 * reversal within the record's noise band is noise: xf holds the last
 * extreme until x has come back by more than the band
 *   band = 2 a s,  s = 1.4826 median|x_{i+1} - 2 x_i + x_{i-1}| / sqrt 6,
 *   a = sqrt(2 ln(100 n))
 * (the second differences of a ramp vanish, those of white noise of SD s
 * have SD sqrt(6) s; by the Chernoff bound P(|e| > a s) <= exp(-a^2 / 2),
 * all n samples lie within a s of the command with probability >= 99 %).
 * A record that repeats a value at one sample in ten or more is a command
 * without noise (sensor noise does not repeat its values; a staircase
 * would read as noise): band 0 and xf = x, as for a record without
 * noise. xf and the scratch d2 hold n doubles each. docs/CALIBRATION.md
 * §2. */
static void mft__cft_dc_denoise(const double *x, int n, double *xf, double *d2)
{
    double band = 0.0, xe = n > 0 ? x[0] : 0.0;
    int i, sgn = 0;
    for (i = 1; i < n; ++i) sgn += x[i] == x[i - 1];
    if (n >= 8 && 10 * sgn < n - 1) { /* else a command that holds its values exactly: no noise */
        for (i = 1; i + 1 < n; ++i) d2[i - 1] = fabs(x[i + 1] - 2.0 * x[i] + x[i - 1]);
        band = 2.0 * sqrt(2.0 * log(100.0 * n)) * 1.4826 * mft__cal_select_k(d2, n - 2, (n - 2) / 2) / sqrt(6.0);
    }
    sgn = 0;
    for (i = 0; i < n; ++i) {
        double dx = x[i] - xe;
        if (sgn == 0 ? fabs(dx) > band : dx * sgn >= 0.0 || -dx * sgn > band) {
            if (dx != 0.0) sgn = dx > 0.0 ? 1 : -1;
            xe = x[i];
        }
        xf[i] = xe;
    }
}

/* the march of mft__cft_sim_disp along the crosshead history x */
static int mft__cft_dc_run(mft__cft_env *E, const mft_cft_model *m, int n, const double *t, const double *x,
                           double *F, double *w_out, double W, double C, double d0, int rate, int nsub)
{
    mft__cft_dc D;
    double st[MFT_CAL_MAX_FOLDS][3];
    int i, j, k, nf = m->folds, rc;
    /* at rest at F = 0, then quasi-statically to the first position */
    mft__cft_start(E, m, 0.0, W, st);
    if (!E->ok) return MFT_ERR_LAW_UNSTABLE;
    mft__cft_dc_init(&D, E, nf, st, W, C, d0);
    for (i = 0; i < n; ++i) {
        double sumw = 0.0;
        if (i == 0 || !rate) {
            D.A = 0.0;
            for (j = 0; j < nf; ++j) { D.qr[j] = 0.0; D.wn[j] = D.w[j]; }
            if (i == 0 || x[i] != x[i - 1]) {
                rc = mft__cft_dc_march(&D, x[i]);
                if (rc) return rc;
            }
        } else {
            double dt = (t[i] - t[i - 1]) / nsub;
            double rel = E->kv > 0.0 ? 1.0 / (1.0 + dt / E->tau) : 0.0;
            /* a straight ramp, or a step just after the earlier sample where
             * the record holds a level before and after it (a stepwise
             * command, as under force control) */
            int step = m->stepwise || mft__cft_is_step(x, n, i);
            D.A = E->c / dt + E->S * E->kv * rel;
            D.rel = rel;
            for (k = 1; k <= nsub; ++k) {
                for (j = 0; j < nf; ++j) { D.wn[j] = D.w[j]; D.qr[j] = st[j][1] * rel; }
                rc = mft__cft_dc_march(&D, step ? x[i] : x[i - 1] + (x[i] - x[i - 1]) * (double)k / nsub);
                if (rc) return rc;
                for (j = 0; j < nf; ++j) st[j][1] = (st[j][1] + E->S * E->kv * (D.w[j] - D.wn[j])) * rel;
            }
        }
        for (j = 0; j < nf; ++j) sumw += D.w[j];
        F[i] = D.F;
        if (w_out) for (j = 0; j < nf; ++j) w_out[(size_t)i * nf + j] = D.w[j];
        (void)sumw;
    }
    return MFT_OK;
}

static int mft__cft_sim_disp(mft__cft_env *E, const mft_cft_model *m, int n, const double *t,
                             const double *xr, double *F, double *w_out, double W, double C, double d0)
{
    double *xf = NULL;
    int rate = t && (E->c > 0.0 || E->kv > 0.0), nsub, rc;
    nsub = rate ? (m->substeps > 0 ? (m->substeps < 10 ? 1 << m->substeps : 1024) : 8) : 1;
    if (E->Ff > 0.0 && n > 0) { /* the record's noise band (friction only) */
        xf = (double *)MFT_MALLOC(sizeof(double) * 2 * (size_t)n, NULL);
        if (!xf) return MFT_ERR_NOMEM;
        mft__cft_dc_denoise(xr, n, xf, xf + n);
    }
    rc = mft__cft_dc_run(E, m, n, t, xf ? xf : xr, F, w_out, W, C, d0, rate, nsub);
    if (xf) MFT_FREE(xf, NULL);
    return rc;
}

/* 1 if every v[0..n-1] is finite: v - v is 0 exactly then, NaN else, and
 * a sum of them 0 or NaN (four sums, without a branch per value) */
static int mft__cft_finite_all(const double *v, int n)
{
    double s[4] = {0.0, 0.0, 0.0, 0.0};
    int i;
    for (i = 0; i + 4 <= n; i += 4) {
        s[0] += v[i] - v[i];
        s[1] += v[i + 1] - v[i + 1];
        s[2] += v[i + 2] - v[i + 2];
        s[3] += v[i + 3] - v[i + 3];
    }
    for (; i < n; ++i) s[0] += v[i] - v[i];
    return s[0] + s[1] + s[2] + s[3] == 0.0;
}

/* the checks of mft_cft_simulate and its environment E, W, C, d0 (MFT_OK
 * or the error code it returns) */
static int mft__cft_setup(const mft_cft_model *m, int n, const double *t, const double *in, mft__cft_env *E,
                          double *W, double *C, double *d0)
{
    int nf = m->folds, i, j, p;
    if (nf < 1 || nf > MFT_CAL_MAX_FOLDS || !(m->R > 0.0) || !mft__finite(m->R) || m->law.nseg < 1 ||
        m->law.nseg > MFT_LAW_MAX_SEG || m->start_open < 0 || m->start_open > nf ||
        (m->control != 0 && m->control != 1) || (m->stepwise != 0 && m->stepwise != 1) ||
        !mft__finite(m->force_scale) || m->force_scale < 0.0 ||
        !mft__finite(m->gravity_sign))
        return MFT_ERR_ARG;
    for (j = 0; j < m->law.nseg; ++j)
        if (!mft__finite(m->law.k[j]) || (j + 1 < m->law.nseg && !mft__finite(m->law.brk[j]))) return MFT_ERR_NONFINITE;
    for (p = 0; p < MFT_CAL_P_COUNT; ++p) if (!mft__finite(m->effect[p])) return MFT_ERR_NONFINITE;
    if (!mft__cft_finite_all(in, n) || (t && !mft__cft_finite_all(t, n))) return MFT_ERR_NONFINITE;
    E->law = &m->law;
    E->S = 2.0 * MFT__PI * m->R * (m->force_scale > 0.0 ? m->force_scale : 1.0);
    E->c = m->effect[MFT_CAL_P_DAMPING];
    E->Ff = m->effect[MFT_CAL_P_FRICTION];
    E->w0 = m->effect[MFT_CAL_P_REST_OFFSET];
    E->kv = m->effect[MFT_CAL_P_CREEP_K];
    E->tau = m->effect[MFT_CAL_P_CREEP_TAU];
    E->ok = 1;
    mft__cft_env_reset(E);
    *W = m->effect[MFT_CAL_P_WEIGHT] * m->gravity_sign;
    *C = m->effect[MFT_CAL_P_COMPLIANCE];
    *d0 = m->effect[MFT_CAL_P_SENSOR_OFFSET];
    if (!mft__finite(E->S) || E->c < 0.0 || E->Ff < 0.0 || E->kv < 0.0 || *C < 0.0 || (E->kv > 0.0 && !(E->tau > 0.0)))
        return MFT_ERR_ARG;
    if (t && (E->c > 0.0 || E->kv > 0.0))
        for (i = 1; i < n; ++i) if (!(t[i] > t[i - 1])) return MFT_ERR_ARG;
    return MFT_OK;
}

/* The first sample for every number k = 0..folds of folds started open:
 * y0[k] and ok[k] (0 where mft_cft_simulate of that one sample with
 * start_open = k fails), the same numbers as those calls; the checks and
 * each fold's two start states (closed, open) are done once. MFT_OK, or
 * the code of the checks. */
static int mft__cft_first(const mft_cft_model *m, const double *t, const double *in, double *y0, int *ok)
{
    mft_cft_model m0 = *m;
    mft__cft_env E, Q;
    double W, C, d0, s[2][MFT_CAL_MAX_FOLDS][3], wopen, F0;
    int okf[2][MFT_CAL_MAX_FOLDS], j, k, o, nf = m->folds, rc;
    m0.start_open = 0;
    rc = mft__cft_setup(&m0, 1, t, in, &E, &W, &C, &d0);
    if (rc) return rc;
    F0 = m->control == 1 ? 0.0 : in[0]; /* displacement control: at rest at F = 0 first */
    mft__cft_quasi(&E, &Q);
    wopen = E.w0 + (m->law.nseg > 1 ? m->law.brk[m->law.nseg - 2] : 0.0);
    for (j = 0; j < nf; ++j)
        for (o = 0; o < 2; ++o) { /* as mft__cft_start */
            double z[3];
            z[0] = o ? (wopen > 0.0 ? wopen : 0.0) : 0.0;
            z[1] = 0.0;
            z[2] = 0.0;
            Q.ok = 1;
            mft__cft_step(&Q, z, 1.0, MFT__CFT_LVL - 1, F0 + W * (double)(nf - j), s[o][j]);
            okf[o][j] = Q.ok;
        }
    for (k = 0; k <= nf; ++k) {
        double sumw = 0.0, st[MFT_CAL_MAX_FOLDS][3];
        ok[k] = 1;
        for (j = 0; j < nf; ++j) { /* the sum in the order of mft_cft_simulate */
            o = j < k;
            memcpy(st[j], s[o][j], sizeof st[j]);
            sumw += s[o][j][0];
            ok[k] &= okf[o][j];
        }
        if (m->control == 1 && ok[k]) {
            mft__cft_dc D;
            mft__cft_dc_init(&D, &E, nf, st, W, C, d0);
            ok[k] = mft__cft_dc_march(&D, in[0]) == MFT_OK;
            y0[k] = D.F;
        } else
            y0[k] = sumw + C * in[0] + d0;
        ok[k] &= mft__cft_finite_all(&y0[k], 1);
    }
    return MFT_OK;
}

/* Under force control without weight every fold carries the same load, and
 * a step is a pure function of the fold's state and its load: a fold that
 * starts in the state of the one before it stays its copy. tw[j] is the
 * first fold of fold j's run of such copies (mft_cft_simulate steps that one
 * and reads it for the others: the same numbers). */
static void mft__cft_twins(int nf, double st[][3], double W, int *tw)
{
    int j;
    for (j = 0; j < nf; ++j)
        tw[j] = j > 0 && W == 0.0 && memcmp(st[j], st[j - 1], sizeof st[j]) == 0 ? tw[j - 1] : j;
}

MFT__DEF mft_result mft_cft_simulate(const mft_cft_model *m, int n, const double *t, const double *in,
                              double *out, double *w_out)
{
    double st[MFT_CAL_MAX_FOLDS][3], W, C, d0, uo = 0.0;
    mft__cft_env E;
    int nf, i, j, rate, depth, rc, tw[MFT_CAL_MAX_FOLDS];
    if (!m || !in || !out || n < 0) return MFT_ERR_ARG;
    rc = mft__cft_setup(m, n, t, in, &E, &W, &C, &d0);
    if (rc) return (mft_result)(rc);
    nf = m->folds;
    rate = t && (E.c > 0.0 || E.kv > 0.0);
    if (m->control == 1) {
        rc = mft__cft_sim_disp(&E, m, n, t, in, out, w_out, W, C, d0);
        if (rc) return (mft_result)(rc);
    } else {
        depth = m->substeps > 0 ? (m->substeps < 12 ? m->substeps : 12) : 6;
        for (i = 0; i < n; ++i) {
            double sumw = 0.0;
            if (i > 0 && !rate && in[i] == in[i - 1]) { /* rate independent: same F, same state */
                out[i] = uo;
                if (w_out) memcpy(w_out + (size_t)i * nf, w_out + (size_t)(i - 1) * nf, sizeof(double) * (size_t)nf);
                continue;
            }
            if (i == 0) {
                mft__cft_start(&E, m, in[0], W, st);
                mft__cft_twins(nf, st, W, tw);
            }
            /* between samples the force is a straight ramp, or a step
             * just after the earlier sample where the record holds a
             * level before and after it (a stepwise command) */
            int step = m->stepwise || mft__cft_is_step(in, n, i);
            for (j = 0; j < nf; ++j) {
                double Fi = in[i] + W * (double)(nf - j);
                if (i == 0 || tw[j] != j) {
                } else if (rate) {
                    double Fa = (step ? in[i] : in[i - 1]) + W * (double)(nf - j);
                    mft__cft_adapt(&E, st[j], t[i] - t[i - 1], Fa, Fi, depth, 2e-4, NULL);
                } else { /* rate independent: one solve at the new F (in place) */
                    mft__cft_step(&E, st[j], 1.0, MFT__CFT_LVL - 1, Fi, st[j]);
                }
                sumw += st[tw[j]][0];
            }
            if (!E.ok) return MFT_ERR_LAW_UNSTABLE;
            out[i] = uo = sumw + C * in[i] + d0;
            if (w_out) for (j = 0; j < nf; ++j) w_out[(size_t)i * nf + j] = st[tw[j]][0];
        }
    }
    return mft__cft_finite_all(out, n) ? MFT_OK : MFT_ERR_NONFINITE;
}


/* ---- >>calibration-mft : the MFT forward model ------------------------- */
/* one simulation's solver state: the core model, the unknowns x and a
 * backup xs (nx each), the Newton workspace, and three option sets (the
 * default, a long relaxation for a snap, the same with a loose tolerance) */
typedef struct mft__cal_mftsim {
    mft_model *model;
    double *x, *xs;
    void *work;
    int nx;
    mft_newton_opts o, o2, o3;
    mft_load L;
} mft__cal_mftsim;

/* the force history F (n) -> u (n); u(F; a) = u(F/a; 1) */
static int mft__cal_mft_force(mft__cal_mftsim *S, const mft_cal_mft_model *mm, int n, const double *F,
                              double *u, double *ur, double *theta)
{
    double *x = S->x, *xs = S->xs, a = mm->force_scale > 0.0 ? mm->force_scale : 1.0, Fprev = 0.0;
    double dFm = mm->max_dF > 0.0 ? mm->max_dF : 0.02, C = mm->effect[MFT_CAL_P_COMPLIANCE];
    double d0 = mm->effect[MFT_CAL_P_SENSOR_OFFSET];
    int i, rc = MFT_OK, nx = S->nx;
    mft_solve_info inf;
    mft_end e;
    S->L.control = MFT_CONTROL_FORCE;
    for (i = 0; i < n && rc == MFT_OK; ++i) {
        double target = F[i] / a;
        int k, nsub;
        if (!mft__finite(target)) { rc = MFT_ERR_NONFINITE; break; }
        {
            /* bounded: an increment that needs more than 10^6 solves is an
             * input error (a typo like -66000 N), not a long computation */
            double ns = ceil(fabs(target - Fprev) / dFm - 1e-9);
            if (!(ns <= 1e6)) { rc = MFT_ERR_CAPACITY; break; }
            nsub = (int)ns;
        }
        if (nsub < 1) nsub = i == 0 ? 1 : 0;
        for (k = 1; k <= nsub && rc == MFT_OK; ++k) {
            double f0 = Fprev + (target - Fprev) * (k - 1) / nsub, f1 = Fprev + (target - Fprev) * k / nsub;
            int j, nn = 1, tries;
            memcpy(xs, x, sizeof(double) * (size_t)nx);
            /* a snap: relax longer; if that stalls, redo the increment from
             * the last converged state in 4, then 16 smaller steps */
            for (tries = 0; tries < 3; ++tries, nn *= 4) {
                if (tries) memcpy(x, xs, sizeof(double) * (size_t)nx);
                for (j = 1, rc = MFT_OK; j <= nn && rc == MFT_OK; ++j) {
                    S->L.Fz = f0 + (f1 - f0) * j / nn;
                    rc = mft_newton(S->model, &S->L, x, &S->o, &inf, S->work);
                    if (rc) rc = mft_newton(S->model, &S->L, x, &S->o2, &inf, S->work);
                }
                if (rc == MFT_OK) break;
            }
            if (rc) { /* last resort: a looser tolerance (a creeping contact multiplier) */
                rc = mft_newton(S->model, &S->L, x, &S->o3, &inf, S->work);
            }
        }
        Fprev = target;
        mft_end_outputs(S->model, x, &e);
        u[i] = e.uz + C * F[i] + d0;
        if (ur) ur[i] = e.us;
        if (theta) theta[i] = e.theta;
    }
    return rc;
}

/* Displacement control: carry the state x (end displacement u1) to the end
 * displacement u2 with MFT_CONTROL_DISP solves in increments of at most
 * dum; a failed increment is redone from the start in 16, then 256 times
 * smaller ones. Writes the reaction (unit force scale) to *F. */
static int mft__cal_mft_dstep(mft__cal_mftsim *S, double *xb, double u1, double u2, double dum, double *F)
{
    mft_solve_info inf;
    int k, nsub, tries, rc = MFT_OK;
    double ns;
    memcpy(xb, S->x, sizeof(double) * (size_t)S->nx);
    for (tries = 0; tries < 3; ++tries, dum /= 16.0) {
        ns = ceil(fabs(u2 - u1) / dum - 1e-9);
        if (!(ns <= 1e6)) return MFT_ERR_CAPACITY;
        nsub = ns < 1.0 ? 1 : (int)ns;
        if (tries) memcpy(S->x, xb, sizeof(double) * (size_t)S->nx);
        for (k = 1, rc = MFT_OK; k <= nsub && rc == MFT_OK; ++k) {
            S->L.uz = u1 + (u2 - u1) * k / nsub;
            rc = mft_newton(S->model, &S->L, S->x, &S->o, &inf, S->work);
            if (rc) rc = mft_newton(S->model, &S->L, S->x, &S->o2, &inf, S->work);
            if (rc) rc = mft_newton(S->model, &S->L, S->x, &S->o3, &inf, S->work);
        }
        if (rc == MFT_OK) break;
    }
    *F = -S->x[S->nx - 1];
    return rc;
}

/* One row under displacement control: the tube's end displacement u solves
 * h(u) = u + C F(u) - xt = 0 (xt = crosshead - d0, F = a times the unit
 * reaction). Without compliance u = xt. With it, the state is marched from
 * the last row's u in the direction that lowers |h| (first increment from
 * the last tangent stiffness *kt, doubled up to dum) until h changes sign:
 * the first root in the direction of motion, which is the stable state a
 * compliant machine snaps to when the chain's descent is steeper than -1/C;
 * then regula falsi (Illinois) in that last increment. The closed tube is
 * rigid in compression: it cannot shorten below its rest position us
 * (docs/CALIBRATION.md section 11), so a row with xt <= us sits on the stop,
 * the state is carried to us and the force is what the stop carries:
 * (xt - us)/C with compliance, any F <= 0 without (*on = 1). */
static int mft__cal_mft_drow(mft__cal_mftsim *S, double *xb, double *xc, double xt, double C, double a,
                             double us, double *up, double *Fp, double *kt, double dum, int *on)
{
    double ulo = *up, hlo = *up + C * *Fp - xt, uhi = ulo, hhi = hlo, step, Fu = 0.0, tol = 1e-10 * (1.0 + fabs(xt));
    double Flo = *Fp, Fhi = *Fp;
    int it, rc = MFT_OK, dir, side = 0;
    size_t sz = sizeof(double) * (size_t)S->nx;
    *on = xt <= us;
    if (*on || C == 0.0) {
        double ut = *on ? us : xt;
        if (ut != *up) rc = mft__cal_mft_dstep(S, xb, *up, ut, dum, &Fu);
        else Fu = *Fp / a;
        if (*on) Fu = C > 0.0 ? (xt - us) / C / a : 0.0;
        *up = ut;
        *Fp = a * Fu;
        return rc;
    }
    if (fabs(hlo) <= tol) return MFT_OK;
    if (!(fabs(xt - *up) / dum <= 1e6)) return MFT_ERR_CAPACITY; /* as a rigid machine's increment */
    dir = hlo < 0.0 ? 1 : -1;
    step = 1.5 * fabs(hlo / (1.0 + C * *kt));
    step = step < 1e-12 ? 1e-12 : step > dum ? dum : step;
    for (it = 0; fabs(hhi) > tol && (hhi > 0.0) == (hlo > 0.0); ++it) { /* march to a sign change */
        if (it > 1000000) return MFT_ERR_CAPACITY;
        if (it) { ulo = uhi; hlo = hhi; Flo = Fhi; step = 2.0 * step < dum ? 2.0 * step : dum; }
        memcpy(xc, S->x, sz);
        if (dir < 0 && ulo <= us) return MFT_ERR_NOT_CONVERGED; /* h(us) = us - xt < 0: cannot happen */
        uhi = ulo + dir * step;
        if (dir < 0 && uhi < us) uhi = us;
        if ((rc = mft__cal_mft_dstep(S, xb, ulo, uhi, dum, &Fu))) return rc;
        Fhi = a * Fu;
        hhi = uhi + C * Fhi - xt;
    }
    for (it = 0; it < 200 && fabs(hhi) > tol && fabs(hlo) > tol && fabs(uhi - ulo) > tol; ++it) {
        double um = uhi - hhi * (uhi - ulo) / (hhi - hlo), hm; /* Illinois on [ulo, uhi] */
        memcpy(S->x, xc, sz);
        if ((rc = mft__cal_mft_dstep(S, xb, ulo, um, dum, &Fu))) return rc;
        hm = um + C * a * Fu - xt;
        if ((hm > 0.0) == (hlo > 0.0)) {
            ulo = um; hlo = hm; Flo = a * Fu; memcpy(xc, S->x, sz);
            if (side == -1) hhi *= 0.5;
            side = -1;
        } else {
            uhi = um; hhi = hm; Fhi = a * Fu;
            if (side == 1) hlo *= 0.5;
            side = 1;
        }
    }
    if (fabs(hhi) > tol && fabs(hlo) > tol && fabs(uhi - ulo) > tol) return MFT_ERR_NOT_CONVERGED;
    if (fabs(hlo) <= tol && !(fabs(hhi) <= tol)) { uhi = ulo; Fhi = Flo; side = -1; }
    if (side == -1) { /* S->x is not at uhi: from the state at ulo (past a jump of F: the state after it) */
        memcpy(S->x, xc, sz);
        if (uhi != ulo && (rc = mft__cal_mft_dstep(S, xb, ulo, uhi, dum, &Fu))) return rc;
    }
    *kt = uhi != *up ? (Fhi - *Fp) / (uhi - *up) : *kt;
    if (!(C * *kt > -0.9)) *kt = 0.0;
    *up = uhi;
    *Fp = Fhi;
    return MFT_OK;
}

/* the crosshead history xh (n) -> F (n), from the reference state */
static int mft__cal_mft_disp(mft__cal_mftsim *S, const mft_cal_mft_model *mm, int n, const double *xh,
                             double *F, double *ur, double *theta)
{
    double a = mm->force_scale > 0.0 ? mm->force_scale : 1.0, C = mm->effect[MFT_CAL_P_COMPLIANCE];
    double d0 = mm->effect[MFT_CAL_P_SENSOR_OFFSET], dum = mm->max_du > 0.0 ? mm->max_du : 0.01;
    double *xb = S->xs, *xc = S->xs + S->nx, up, Fp = 0.0, kt = 0.0, us;
    int i, on, rc = MFT_OK;
    mft_end e;
    S->L.control = MFT_CONTROL_DISP;
    mft_end_outputs(S->model, S->x, &e);
    up = us = e.uz; /* the rest position of the closed tube: the stop */
    for (i = 0; i < n && rc == MFT_OK; ++i) {
        if (!mft__finite(xh[i])) return MFT_ERR_NONFINITE;
        rc = mft__cal_mft_drow(S, xb, xc, xh[i] - d0, C, a, us, &up, &Fp, &kt, dum, &on);
        if (rc) break;
        F[i] = on && C == 0.0 && mm->F_meas ? (mm->F_meas[i] < 0.0 ? mm->F_meas[i] : 0.0) : Fp;
        mft_end_outputs(S->model, S->x, &e);
        if (ur) ur[i] = e.us;
        if (theta) theta[i] = e.theta;
    }
    return rc;
}

MFT__DEF mft_result mft_cal_mft_simulate(const mft_cal_mft_model *mm, int n, const double *in, double *out,
                                  double *ur, double *theta, void *alloc_ctx)
{
    mft_config c;
    mft__cal_mftsim S;
    mft_solve_info inf;
    void *mem;
    size_t msz;
    int p, rc;
    if (!mm || !in || !out || n < 0) return MFT_ERR_ARG;
    if (!mft__finite(mm->max_dF) || mm->max_dF < 0.0 || !mft__finite(mm->force_scale) || !mft__finite(mm->max_du) ||
        mm->max_du < 0.0 || (mm->control != 0 && mm->control != 1))
        return MFT_ERR_ARG;
    for (p = 0; p < MFT_CAL_P_COUNT; ++p)
        if (p != MFT_CAL_P_COMPLIANCE && p != MFT_CAL_P_SENSOR_OFFSET && mm->effect[p] != 0.0)
            return MFT_ERR_UNSUPPORTED;
    if (mm->control == 1 && !(mm->effect[MFT_CAL_P_COMPLIANCE] >= 0.0)) return MFT_ERR_ARG;
    memset(&c, 0, sizeof c);
    c.n_modules = mm->n_modules;
    c.R = mm->R;
    c.l = mm->l;
    c.beta_deg = mm->beta_deg;
    c.circ_default = mm->circ;
    c.helic_default = mm->helic;
    if (mm->n_modules < 1 || mm->n_modules > MFT_MAX_MODULES) return MFT_ERR_ARG;
    msz = (sizeof(mft_model) + sizeof(double) - 1) / sizeof(double) * sizeof(double);
    mem = MFT_MALLOC(msz + sizeof(double) * (size_t)(3 * (9 * MFT_MAX_MODULES + 2)) +
                     mft_newton_workspace_size(9 * MFT_MAX_MODULES + 2), alloc_ctx);
    if (!mem) return MFT_ERR_NOMEM;
    memset(&S, 0, sizeof S);
    S.model = (mft_model *)mem;
    rc = mft_model_init(S.model, &c, NULL, 0);
    if (rc) { MFT_FREE(mem, alloc_ctx); return (mft_result)(rc); }
    S.nx = mft_model_nx(S.model, mm->control == 1 ? MFT_CONTROL_DISP : MFT_CONTROL_FORCE);
    S.x = (double *)((char *)mem + msz);
    S.xs = S.x + (9 * MFT_MAX_MODULES + 2);
    S.work = (void *)(S.xs + 2 * (9 * MFT_MAX_MODULES + 2));
    rc = mft_reference(S.model, mm->control == 1 ? MFT_CONTROL_DISP : MFT_CONTROL_FORCE, S.x, &inf);
    S.o = mft_newton_opts_default();
    if (mm->tol_res > 0.0) S.o.tol_res = mm->tol_res;
    S.o2 = S.o;
    S.o2.relax = 1;
    S.o2.max_iter = 2000;
    S.o3 = S.o2;
    S.o3.tol_res = 1e-6;
    S.o3.tol_step = 1e-6;
    if (rc == MFT_OK)
        rc = mm->control == 1 ? mft__cal_mft_disp(&S, mm, n, in, out, ur, theta)
                              : mft__cal_mft_force(&S, mm, n, in, out, ur, theta);
    MFT_FREE(mem, alloc_ctx);
    return (mft_result)(rc);
}

/* the built-in forward function of the loop for MFT data: laws fixed, the
 * raw MFT response of a trial cached per specimen force scale (compliance
 * and sensor offset are added afterwards, so fitting them costs nothing) */
typedef struct mft__cal_mftfw {
    mft_cal_mft_model base;
    double *raw;   /* (2n) cached u without effects, two slots per trial   */
    double *scale; /* (2 ntrial) force scale of each slot, 0 = empty        */
    int    *last;  /* (ntrial) slot used last                               */
    void   *ctx;
} mft__cal_mftfw;

static int mft__cal_mft_forward(void *user, const mft_cal_data *d, int trial, const mft_law *law,
                                double fs, const double effect[MFT_CAL_P_COUNT], double *u)
{
    mft__cal_mftfw *W = (mft__cal_mftfw *)user;
    int a = d->trial_start[trial], n = d->trial_start[trial + 1] - a, i, p, rc, slot;
    const double *F = d->col[MFT_CAL_COL_F] + a, *raw;
    for (p = 0; p < MFT_CAL_P_COUNT; ++p)
        if (p != MFT_CAL_P_COMPLIANCE && p != MFT_CAL_P_SENSOR_OFFSET && effect[p] != 0.0)
            return MFT_ERR_UNSUPPORTED;
    if (d->control == 1) { /* compliance and offset enter the solve: no cache */
        mft_cal_mft_model m = W->base;
        m.circ = *law;
        m.force_scale = fs;
        m.effect[MFT_CAL_P_COMPLIANCE] = effect[MFT_CAL_P_COMPLIANCE];
        m.effect[MFT_CAL_P_SENSOR_OFFSET] = effect[MFT_CAL_P_SENSOR_OFFSET];
        m.F_meas = F;
        return mft_cal_mft_simulate(&m, n, d->col[MFT_CAL_COL_U] + a, u, NULL, NULL, W->ctx);
    }
    /* two slots: the base point and one perturbed specimen scale alternate
     * in the finite-difference Jacobian */
    if (W->scale[2 * trial] == fs) slot = 0;
    else if (W->scale[2 * trial + 1] == fs) slot = 1;
    else {
        mft_cal_mft_model m = W->base;
        slot = W->last[trial] ^ 1;
        m.circ = *law;
        m.force_scale = fs;
        W->scale[2 * trial + slot] = 0.0;
        rc = mft_cal_mft_simulate(&m, n, F, W->raw + 2 * a + slot * n, NULL, NULL, W->ctx);
        if (rc) return rc;
        W->scale[2 * trial + slot] = fs;
    }
    W->last[trial] = slot;
    raw = W->raw + 2 * a + slot * n;
    for (i = 0; i < n; ++i)
        u[i] = raw[i] + effect[MFT_CAL_P_COMPLIANCE] * F[i] + effect[MFT_CAL_P_SENSOR_OFFSET];
    return MFT_OK;
}

/* structure: mft and no forward function: install the built-in MFT model
 * (raw: 2n + 3 ntrial doubles). Returns 1 if installed. */
static int mft__cal_mft_install(const mft_cal_data *d, mft_cal_opts *o, mft__cal_mftfw *W, double *raw)
{
    int tr;
    memset(W, 0, sizeof *W);
    if (!d || d->structure != 1 || o->forward) return 0;
    W->base.n_modules = d->modules;
    W->base.R = d->R;
    W->base.l = d->l;
    W->base.beta_deg = d->beta_deg;
    if (o->mft_circ.nseg > 0) W->base.circ = o->mft_circ; else mft_law_table_s1_circ(&W->base.circ);
    if (o->mft_helic.nseg > 0) W->base.helic = o->mft_helic; else mft_law_table_s1_helic(&W->base.helic);
    W->base.max_dF = o->mft_max_dF;
    W->base.control = d->control == 1;
    W->raw = raw;
    W->scale = raw + 2 * d->n;
    W->last = (int *)(W->scale + 2 * d->ntrial);
    for (tr = 0; tr < d->ntrial; ++tr) W->scale[2 * tr] = W->scale[2 * tr + 1] = 0.0, W->last[tr] = 1;
    W->ctx = o->alloc_ctx;
    o->forward = mft__cal_mft_forward;
    o->forward_user = W;
    return 1;
}


/* ---- >>calibration-lsq : Levenberg-Marquardt on the core's kernels ------ */
/* Pseudo-inverse of the symmetric PSD matrix M (n x n) after column scaling,
 * with the core's mft_sym_eig; out (n x n). Returns the rank, writes the
 * 2-norm condition of the scaled square root (1e300 when rank deficient).
 * work: 2 n^2 + 2 n doubles. */
static int mft__cal_pinv(const double *M, int n, double *out, double *cond, double *work)
{
    double *a = work, *V = work + (size_t)n * n, *ev = V + (size_t)n * n, *sc = ev + n;
    double emax = 0.0, emin = HUGE_VAL, thr;
    int i, j, k, rank = 0, nz = 0;
    for (i = 0; i < n; ++i) sc[i] = M[i * n + i] > 0.0 ? 1.0 / sqrt(M[i * n + i]) : 0.0;
    for (i = 0; i < n; ++i) nz += sc[i] > 0.0;
    for (i = 0; i < n; ++i)
        for (j = 0; j < n; ++j) a[i * n + j] = M[i * n + j] * sc[i] * sc[j];
    mft_sym_eig(n, a, ev, V);
    for (i = 0; i < n; ++i) if (ev[i] > emax) emax = ev[i];
    thr = emax * 1e-12;
    for (i = 0; i < n; ++i)
        if (ev[i] > thr) { ++rank; if (ev[i] < emin) emin = ev[i]; }
    for (i = 0; i < n; ++i)
        for (j = 0; j < n; ++j) {
            double s = 0.0;
            for (k = 0; k < n; ++k)
                if (ev[k] > thr) s += V[i * n + k] * V[j * n + k] / ev[k];
            out[i * n + j] = s * sc[i] * sc[j];
        }
    if (cond) *cond = (rank == nz && rank > 0) ? sqrt(emax / emin) : 1e300;
    return rank;
}

static double mft__cal_dot(const double *a, const double *b, int n)
{
    double s = 0.0;
    int i;
    for (i = 0; i < n; ++i) s += a[i] * b[i];
    return s;
}

/* J^T J (np x np) and J^T r of the m x np row-major J */
static void mft__cal_normal(const double *J, const double *r, int m, int np, double *JTJ, double *g)
{
    int i, j, k;
    for (i = 0; i < np * np; ++i) JTJ[i] = 0.0;
    if (g) for (i = 0; i < np; ++i) g[i] = 0.0;
    for (k = 0; k < m; ++k) {
        const double *Jk = J + (size_t)k * np;
        for (i = 0; i < np; ++i) {
            double v = Jk[i];
            if (v == 0.0) continue;
            if (g) g[i] += v * r[k];
            for (j = 0; j <= i; ++j) JTJ[i * np + j] += v * Jk[j];
        }
    }
    for (i = 0; i < np; ++i)
        for (j = 0; j < i; ++j) JTJ[j * np + i] = JTJ[i * np + j];
}

/* Forward-difference Jacobian at theta (resid already called at theta with -1). */
static void mft__cal_jac(mft_cal_resid_fn resid, void *user, int np, int m, const double *theta,
                         const double *step, const double *r, double *J, double *th, double *rt)
{
    int j, i;
    for (j = 0; j < np; ++j) {
        double h = step[j];
        if (h == 0.0) { /* held fixed */
            for (i = 0; i < m; ++i) J[(size_t)i * np + j] = 0.0;
            continue;
        }
        memcpy(th, theta, sizeof(double) * (size_t)np);
        th[j] += h;
        if (resid(user, th, j, rt) != MFT_OK) {
            h = -h;
            th[j] = theta[j] + h;
            if (resid(user, th, j, rt) != MFT_OK) {
                for (i = 0; i < m; ++i) J[(size_t)i * np + j] = 0.0;
                continue;
            }
        }
        for (i = 0; i < m; ++i) J[(size_t)i * np + j] = (rt[i] - r[i]) / h;
    }
}

/* J from mft__cal_jac made one-sided-safe: each entry the smaller of the
 * forward and the backward difference when they agree in sign, else 0
 * (minmod). A residual that jumps within the step (a snap under
 * displacement control moving across a sample) gives one huge one-sided
 * difference and a small other one: that jump is no derivative, and
 * counted as one it shrinks the covariance by orders of magnitude. */
static void mft__cal_jac_limit(mft_cal_resid_fn resid, void *user, int np, int m, const double *theta,
                               const double *step, const double *r, double *J, double *th, double *rt)
{
    int j, i;
    for (j = 0; j < np; ++j) {
        double h = step[j];
        if (h == 0.0) continue;
        memcpy(th, theta, sizeof(double) * (size_t)np);
        th[j] -= h;
        if (resid(user, th, j, rt) != MFT_OK) continue;
        for (i = 0; i < m; ++i) {
            double f = J[(size_t)i * np + j], b = (r[i] - rt[i]) / h;
            J[(size_t)i * np + j] = f * b > 0.0 ? (fabs(f) < fabs(b) ? f : b) : 0.0;
        }
    }
}

MFT__DEF mft_result mft_cal_lsq(mft_cal_resid_fn resid, void *user, int np, int m, double *theta,
                         const double *step, int max_iter, double *cov_unscaled,
                         mft_cal_lsq_info *info, void *alloc_ctx)
{
    double *J, *r, *rt, *th, *JTJ, *A, *gv, *dl, *work, rss, lambda = 1e-3;
    int it, i, rc, at_theta, jac_at_theta = 0; /* J holds the Jacobian at theta */
    size_t need;
    if (info) memset(info, 0, sizeof *info);
    if (!resid || !theta || !step || np < 1 || np > MFT_CAL_MAX_PARAMS || m < 1 || max_iter < 0) return MFT_ERR_ARG;
    for (i = 0; i < np; ++i) if (!mft__finite(theta[i]) || !mft__finite(step[i])) return MFT_ERR_NONFINITE;
    need = (size_t)m * np + 2 * (size_t)m + 4 * (size_t)np * np + 5 * (size_t)np + 16;
    J = (double *)MFT_MALLOC(sizeof(double) * need, alloc_ctx);
    if (!J) return MFT_ERR_NOMEM;
    r = J + (size_t)m * np;
    rt = r + m;
    JTJ = rt + m;
    A = JTJ + (size_t)np * np;
    work = A + (size_t)np * np; /* 2 np^2 + 2 np */
    th = work + 2 * (size_t)np * np + 2 * np;
    gv = th + np;
    dl = gv + np;
    rc = resid(user, theta, -1, r);
    if (rc == MFT_OK) for (i = 0; i < m; ++i) if (!mft__finite(r[i])) { rc = MFT_ERR_NONFINITE; break; }
    if (rc != MFT_OK) { MFT_FREE(J, alloc_ctx); return (mft_result)(rc); }
    rss = mft__cal_dot(r, r, m);
    at_theta = 1;
    for (it = 0; it < max_iter; ++it) {
        double gain = 0.0;
        int tries, accepted = 0;
        if (!at_theta) { (void)resid(user, theta, -1, r); at_theta = 1; }
        mft__cal_jac(resid, user, np, m, theta, step, r, J, th, rt);
        jac_at_theta = 1;
        mft__cal_normal(J, r, m, np, JTJ, gv);
        for (tries = 0; tries < 12 && !accepted; ++tries) {
            double rssn;
            memcpy(A, JTJ, sizeof(double) * (size_t)np * np);
            for (i = 0; i < np; ++i) {
                A[i * np + i] += lambda * (JTJ[i * np + i] > 0.0 ? JTJ[i * np + i] : 1.0) + 1e-300;
                dl[i] = -gv[i];
            }
            if (mft_cholesky_solve(np, A, dl) != MFT_OK) { lambda *= 4.0; continue; }
            for (i = 0; i < np; ++i) th[i] = theta[i] + dl[i];
            at_theta = 0;
            if (resid(user, th, -1, rt) == MFT_OK && (rssn = mft__cal_dot(rt, rt, m)) < rss && mft__finite(rssn)) {
                gain = (rss - rssn) / (rss > 0.0 ? rss : 1.0);
                memcpy(theta, th, sizeof(double) * (size_t)np);
                memcpy(r, rt, sizeof(double) * (size_t)m);
                rss = rssn;
                at_theta = 1;
                jac_at_theta = 0;
                accepted = 1;
                lambda = lambda / 3.0 > 1e-9 ? lambda / 3.0 : 1e-9;
            } else lambda *= 4.0;
        }
        if (info) info->iterations = it + 1;
        if (!accepted || gain < 1e-6) break;
    }
    if (!at_theta) (void)resid(user, theta, -1, r);
    if (info) info->rss = rss;
    if (cov_unscaled || info) {
        double cond = 0.0;
        int rank;
        /* the columns (calls with changed >= 0) leave the state of the
         * last call with -1 (at theta) as it is; after an iteration that
         * accepted no step, J is the Jacobian at theta already */
        if (!jac_at_theta) mft__cal_jac(resid, user, np, m, theta, step, r, J, th, rt);
        mft__cal_jac_limit(resid, user, np, m, theta, step, r, J, th, rt);
        mft__cal_normal(J, r, m, np, JTJ, NULL);
        rank = mft__cal_pinv(JTJ, np, A, &cond, work);
        for (i = 0; i < np; ++i)
            if (step[i] != 0.0 && !(JTJ[i * np + i] > 0.0)) A[i * np + i] = HUGE_VAL;
        if (cov_unscaled) memcpy(cov_unscaled, A, sizeof(double) * (size_t)np * np);
        if (info) { info->rank = rank; info->cond = cond; }
    }
    MFT_FREE(J, alloc_ctx);
    for (i = 0; i < np; ++i) if (!mft__finite(theta[i])) return MFT_ERR_NONFINITE;
    return (mft_result)(mft__finite(rss) ? MFT_OK : MFT_ERR_NONFINITE);
}


/* ---- >>calibration-stats ------------------------------------------------ */
static void mft__cal_sort(double *v, int n)
{
    int i, j;
    for (i = 1; i < n; ++i) {
        double x = v[i];
        for (j = i - 1; j >= 0 && v[j] > x; --j) v[j + 1] = v[j];
        v[j + 1] = x;
    }
}
static double mft__cal_median(double *v, int n) /* sorts v */
{
    if (n <= 0) return 0.0;
    mft__cal_sort(v, n);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
/* quicker median for big arrays: nth element by partial quickselect */
static double mft__cal_select_k(double *v, int n, int k)
{
    int lo = 0, hi = n - 1;
    while (lo < hi) {
        double piv = v[(lo + hi) / 2];
        int i = lo, j = hi;
        while (i <= j) {
            while (v[i] < piv) ++i;
            while (v[j] > piv) --j;
            if (i <= j) { double t = v[i]; v[i] = v[j]; v[j] = t; ++i; --j; }
        }
        if (k <= j) hi = j;
        else if (k >= i) lo = i;
        else break;
    }
    return v[k];
}
static double mft__cal_robust_sd(double *v, int n)
{
    double med;
    int i;
    if (n < 2) return 0.0;
    med = mft__cal_select_k(v, n, n / 2);
    for (i = 0; i < n; ++i) v[i] = fabs(v[i] - med);
    return 1.4826 * mft__cal_select_k(v, n, n / 2);
}


/* rough noise SD of the measured channel before any fit (second
 * differences, white): only the scale of the robust loss and of the first
 * difference steps; the noise floor itself comes from the model residuals */
static double mft__cal_noise_rough(const mft_cal_data *d, const double *y, double *work)
{
    int tr, i, n1 = 0;
    for (tr = 0; tr < d->ntrial; ++tr)
        for (i = d->trial_start[tr] + 2; i < d->trial_start[tr + 1]; ++i)
            work[n1++] = y[i] - 2.0 * y[i - 1] + y[i - 2];
    return n1 >= 2 ? mft__cal_robust_sd(work, n1) / sqrt(6.0) : 0.0;
}


/* ---- >>calibration-fit : parameter vector, residual, validation split --- */
/* theta = [law (5: k1, f1, k3, ws, f2 | 1: k1 | 0: MFT, law fixed)]
 *         [specimen block: nd values per specimen]  [effects]
 * (f1, f2 are the apparent snap forces per length: with gravity they refer
 * to the mean fold load, with friction they include the friction force)
 * with l1 = f1/k1, l2 = ws + f2/k3 (ws: the open stable phase), k2 =
 * (f2 - f1)/(l2 - l1). Specimen s has the law theta_p + dscale_p dev_{s,p}
 * (p over the nd = nlaw law values); a Gaussian shrinkage prior dev ~
 * N(0, tau^2) enters as nd nspec extra residual rows sigma dev / tau. With
 * the law fixed (MFT data) the block is one log force scale per specimen,
 * without a prior. Under force control the RSS is piecewise constant in
 * the snap forces (f1, f2 and their deviations): they are scanned, the
 * rest moves with Levenberg-Marquardt; under displacement control the
 * negative-stiffness segment is traced and everything moves with LM. Creep
 * tau enters as ln tau. */
typedef struct mft__cal_fit {
    const mft_cal_data    *d;
    const mft_cal_opts *opt;
    int    nlaw, nd, nspec, np;
    int    use[MFT_CAL_P_COUNT], pidx[MFT_CAL_P_COUNT];
    int    folds, control;
    double R, gsign;
    const double *xin, *ymeas; /* (n) prescribed input, measured channel    */
    int   *rset;     /* (n) 0 training, 1 held out                              */
    int    which;    /* set covered by the residual                             */
    int   *roff;     /* (ntrial + 1) offset of each trial's rows in r            */
    int    m;        /* data rows in the residual                               */
    int    mprior;   /* prior rows after them                                   */
    double *pred;    /* (n) predictions at the last base theta                  */
    double  delta;   /* > 0: pseudo-Huber residuals with this scale             */
    double *tmp;     /* (longest trial)                                         */
    double  dscale[5], tau, sigma;
    int     one_spec;  /* > 0: the residual covers specimen one_spec - 1 only */
    mft_law fixed;   /* nlaw == 0 (MFT data): the circular law, held fixed      */
    struct mft__cal_memo *memo; /* the last simulations of each trial, or NULL */
} mft__cal_fit;

/* The last MFT__CAL_MEMO simulations of each trial, keyed by the bytes of
 * their model (mft__cal_model into a zeroed struct): the same vector is
 * simulated again by the held-out pass after the training one, by a scan
 * at a point it visited before and by a Jacobian taken again at the same
 * theta. A hit copies the stored prediction, which the simulation (a pure
 * function of the model and the trial's data) would reproduce bit for bit.
 * A second table keeps the number of folds started open (the choice of
 * mft__cal_sim_trial) by the model without its rate terms, which that
 * choice does not read (mft__cft_first runs the rate-free start). The
 * residual rows last made from each trial's prediction at a base point
 * (mft__cal_resid) are kept with that prediction, the selection and the
 * pseudo-Huber scale: rows asked again of the same bits are copied (a
 * Jacobian column that does not move the trial, a point visited again). */
#define MFT__CAL_MEMO 8
enum { MFT__CAL_MEMO_SIM, MFT__CAL_MEMO_START };
typedef struct mft__cal_memo {
    double *y;          /* (MFT__CAL_MEMO n) simulation slot k of a trial at k n + its start */
    mft_cft_model *key; /* (2 MFT__CAL_MEMO ntrial) by table, trial, slot */
    int *val;           /* (2 MFT__CAL_MEMO ntrial) 0 empty, else 1 + the value (folds open) */
    int *next;          /* (2 ntrial) slot to replace next */
    double *rp, *rr;    /* (n each) by trial: the prediction its rows were made from, and those rows */
    double *rd;         /* (ntrial) their pseudo-Huber scale */
    int *rw;            /* (ntrial) their selection (F->which), -1 none */
    int n, ntrial;
} mft__cal_memo;

/* slot of key m for trial tr in table tab, or -1 */
static int mft__cal_memo_find(const mft__cal_memo *M, int tab, const mft_cft_model *m, int tr)
{
    int k, s0;
    if (!M) return -1;
    s0 = (tab * M->ntrial + tr) * MFT__CAL_MEMO;
    for (k = 0; k < MFT__CAL_MEMO; ++k) /* the effects first: a column of a Jacobian differs there */
        if (M->val[s0 + k] && memcmp(M->key[s0 + k].effect, m->effect, sizeof m->effect) == 0 &&
            memcmp(&M->key[s0 + k], m, sizeof *m) == 0)
            return k;
    return -1;
}

/* store key m with value v (>= 0) in the oldest slot; the slot, or -1 */
static int mft__cal_memo_put(mft__cal_memo *M, int tab, const mft_cft_model *m, int tr, int v)
{
    int k, q;
    if (!M) return -1;
    q = tab * M->ntrial + tr;
    k = M->next[q];
    M->next[q] = (k + 1) % MFT__CAL_MEMO;
    memcpy(&M->key[q * MFT__CAL_MEMO + k], m, sizeof *m);
    M->val[q * MFT__CAL_MEMO + k] = 1 + v;
    return k;
}

static int mft__cal_law_from(const double *th, int nlaw, mft_law *law)
{
    double k[3], b[2];
    if (nlaw == 1) return th[0] > 0.0 ? mft_law_linear(law, th[0]) : MFT_ERR_LAW;
    if (!(th[0] > 0.0 && th[1] > 0.0 && th[2] > 0.0)) return MFT_ERR_LAW;
    /* the two stable branches of a fold within three decades of each
     * other: a step that makes one branch rigid (its compliance handed to
     * a series spring) is refused, not followed to k -> infinity */
    if (th[0] > 1e3 * th[2] || th[2] > 1e3 * th[0]) return MFT_ERR_LAW;
    b[0] = th[1] / th[0];
    b[1] = th[3] + th[4] / th[2];
    if (!(b[1] > b[0])) return MFT_ERR_LAW;
    k[0] = th[0];
    k[1] = (th[4] - th[1]) / (b[1] - b[0]);
    k[2] = th[2];
    return mft_law_init(law, 3, k, b);
}

/* The snap forces under force control are scanned specimen by specimen
 * (their RSS is piecewise constant): all their deviations are free and the
 * population value follows as the mean (mft__cal_recentre). Every other
 * deviation is moved by LM: the last specimen's is minus the sum of the
 * others, so that the population law is the mean specimen. */
static int mft__cal_scanned(const mft__cal_fit *F, int p)
{
    return F->nlaw == 5 && F->control == 0 && (p == 1 || p == 4);
}

static double mft__cal_dev(const mft__cal_fit *F, const double *th, int s, int p)
{
    int k;
    double v = 0.0;
    if (s < F->nspec - 1 || mft__cal_scanned(F, p)) return th[F->nlaw + s * F->nd + p];
    for (k = 0; k < F->nspec - 1; ++k) v -= th[F->nlaw + k * F->nd + p];
    return v;
}

/* law values of specimen spec (spec < 0: the population) */
static void mft__cal_law_values(const mft__cal_fit *F, const double *th, int spec, double *tl)
{
    int p;
    for (p = 0; p < F->nlaw; ++p)
        tl[p] = th[p] + (spec >= 0 && F->nd == F->nlaw ? F->dscale[p] * mft__cal_dev(F, th, spec, p) : 0.0);
}

static int mft__cal_model(const mft__cal_fit *F, const double *th, int spec, mft_cft_model *m)
{
    int p;
    double tl[5];
    memset(m, 0, sizeof *m);
    mft__cal_law_values(F, th, spec, tl);
    if (F->nlaw == 5 && F->use[MFT_CAL_P_WEIGHT]) {
        /* with gravity, f1 and f2 refer to the mean fold load F + W (n+1)/2 */
        double sh = F->gsign * th[F->pidx[MFT_CAL_P_WEIGHT]] * (F->folds + 1) / (4.0 * MFT__PI * F->R);
        tl[1] += sh;
        tl[4] += sh;
    }
    if (F->nlaw == 5 && F->use[MFT_CAL_P_FRICTION]) {
        /* with friction, f1 and f2 are the apparent snap forces: the fold
         * snaps open at Lc f1 + Ff and closed at Lc f2 - Ff */
        double sh = th[F->pidx[MFT_CAL_P_FRICTION]] / (2.0 * MFT__PI * F->R);
        tl[1] -= sh;
        tl[4] += sh;
    }
    if (F->nlaw == 0) m->law = F->fixed;
    else if (mft__cal_law_from(tl, F->nlaw, &m->law) != MFT_OK) return MFT_ERR_LAW;
    m->folds = F->folds;
    m->R = F->R;
    m->control = F->control;
    m->gravity_sign = F->gsign;
    /* MFT data (law given): one force scale per specimen, geometric mean 1 */
    m->force_scale = (F->nlaw == 0 && F->nd == 1 && spec >= 0) ? exp(mft__cal_dev(F, th, spec, 0)) : 1.0;
    for (p = 0; p < MFT_CAL_P_COUNT; ++p)
        m->effect[p] = F->use[p] ? th[F->pidx[p]] : 0.0;
    if (F->use[MFT_CAL_P_CREEP_TAU]) m->effect[MFT_CAL_P_CREEP_TAU] = exp(th[F->pidx[MFT_CAL_P_CREEP_TAU]]);
    /* the creep stiffness of a specimen scales with its closed-branch
     * stiffness (kv is the population value) */
    if (F->nlaw > 0 && spec >= 0 && th[0] > 0.0) m->effect[MFT_CAL_P_CREEP_K] *= tl[0] / th[0];
    if (m->effect[MFT_CAL_P_WEIGHT] < 0.0 || m->effect[MFT_CAL_P_DAMPING] < 0.0 ||
        m->effect[MFT_CAL_P_FRICTION] < 0.0 || m->effect[MFT_CAL_P_CREEP_K] < 0.0 ||
        m->effect[MFT_CAL_P_COMPLIANCE] < 0.0 || !mft__finite(m->force_scale))
        return MFT_ERR_ARG;
    return MFT_OK;
}

/* Simulate trial tr into y (the measured channel). The trial starts from
 * its own state: the number of folds open at the first sample is the one
 * whose prediction of the first sample is closest to the measurement. */
static int mft__cal_sim_trial(const mft__cal_fit *F, const double *th, int tr, double *y, double *w)
{
    const mft_cal_data *d = F->d;
    int a = d->trial_start[tr], n = d->trial_start[tr + 1] - a, rc, k, best = 0;
    const double *t = d->col[MFT_CAL_COL_T] ? d->col[MFT_CAL_COL_T] + a : NULL;
    double err = HUGE_VAL;
    mft_cft_model m, key;
    memset(&m, 0, sizeof m); /* every byte of the memo's keys set */
    rc = mft__cal_model(F, th, d->trial_spec[tr], &m);
    if (rc) return rc;
    m.stepwise = d->trial_stepwise ? d->trial_stepwise[tr] : 0;
    if (F->opt && F->opt->forward)
        return F->opt->forward(F->opt->forward_user, d, tr, &m.law, m.force_scale, m.effect, y);
    if (!w && (k = mft__cal_memo_find(F->memo, MFT__CAL_MEMO_SIM, &m, tr)) >= 0) {
        memcpy(y, F->memo->y + (size_t)k * F->memo->n + a, sizeof(double) * (size_t)n);
        return MFT_OK;
    }
    memcpy(&key, &m, sizeof m);
    key.effect[MFT_CAL_P_DAMPING] = key.effect[MFT_CAL_P_CREEP_K] = key.effect[MFT_CAL_P_CREEP_TAU] = 0.0;
    key.substeps = 0;
    if (m.law.nseg > 1 && (k = mft__cal_memo_find(F->memo, MFT__CAL_MEMO_START, &key, tr)) >= 0)
        best = F->memo->val[(MFT__CAL_MEMO_START * F->memo->ntrial + tr) * MFT__CAL_MEMO + k] - 1;
    else if (m.law.nseg > 1) { /* the first sample of every k at once */
        double y0[MFT_CAL_MAX_FOLDS + 1];
        int ok[MFT_CAL_MAX_FOLDS + 1];
        if (mft__cft_first(&m, t, F->xin + a, y0, ok) == MFT_OK)
            for (k = 0; k <= m.folds; ++k)
                if (ok[k] && fabs(y0[k] - F->ymeas[a]) < err - 1e-12 * (1.0 + fabs(y0[k]))) {
                    err = fabs(y0[k] - F->ymeas[a]);
                    best = k;
                }
        (void)mft__cal_memo_put(F->memo, MFT__CAL_MEMO_START, &key, tr, best);
    }
    memcpy(&key, &m, sizeof m); /* the simulation's key */
    m.start_open = best;
    rc = mft_cft_simulate(&m, n, t, F->xin + a, y, w);
    if (!w && rc == MFT_OK && (k = mft__cal_memo_put(F->memo, MFT__CAL_MEMO_SIM, &key, tr, 0)) >= 0)
        memcpy(F->memo->y + (size_t)k * F->memo->n + a, y, sizeof(double) * (size_t)n);
    return rc;
}

/* specimen whose block holds theta index q, or -1 (a global parameter) */
static int mft__cal_nblock(const mft__cal_fit *F) { return F->nd * F->nspec; }

static int mft__cal_param_spec(const mft__cal_fit *F, int q)
{
    if (q < F->nlaw || F->nd == 0 || q >= F->nlaw + mft__cal_nblock(F)) return -1;
    return (q - F->nlaw) / F->nd;
}

/* does a change of theta[q] move trial tr? */
static int mft__cal_moves(const mft__cal_fit *F, int q, int tr)
{
    int s = F->d->trial_spec[tr], sp = q >= 0 ? mft__cal_param_spec(F, q) : -1;
    if (sp < 0) return 1;
    return s == sp || (s == F->nspec - 1 && !mft__cal_scanned(F, (q - F->nlaw) % F->nd));
}

static int mft__cal_resid(void *user, const double *th, int changed, double *r)
{
    mft__cal_fit *F = (mft__cal_fit *)user;
    const mft_cal_data *d = F->d;
    mft__cal_memo *M = F->memo;
    int tr, i, rc;
    for (tr = 0; tr < d->ntrial; ++tr) {
        int a = d->trial_start[tr], n = d->trial_start[tr + 1] - a, need, k = F->roff[tr];
        double *dst;
        if (F->roff[tr + 1] == k) continue;
        need = changed < 0 || mft__cal_moves(F, changed, tr);
        dst = changed < 0 ? F->pred + a : (need ? F->tmp : F->pred + a);
        if (need) {
            rc = mft__cal_sim_trial(F, th, tr, dst, NULL);
            if (rc) return rc;
        }
        if (M && M->rw[tr] == F->which && memcmp(&M->rd[tr], &F->delta, sizeof F->delta) == 0 &&
            memcmp(M->rp + a, dst, sizeof(double) * (size_t)n) == 0) { /* rows made from these bits before */
            memcpy(r + k, M->rr + a, sizeof(double) * (size_t)(F->roff[tr + 1] - k));
            continue;
        }
        for (i = 0; i < n; ++i) {
            double e;
            if (F->rset[a + i] != F->which) continue;
            e = dst[i] - F->ymeas[a + i];
            if (!mft__finite(e)) return MFT_ERR_NONFINITE;
            if (F->delta > 0.0) { /* sign(e) sqrt(2 rho(e)), rho pseudo-Huber */
                double q = e / F->delta, rho = F->delta * F->delta * (sqrt(1.0 + q * q) - 1.0);
                e = e < 0.0 ? -sqrt(2.0 * rho) : sqrt(2.0 * rho);
            }
            r[k++] = e;
        }
        if (M && changed < 0) { /* a base point: its rows kept */
            memcpy(M->rp + a, dst, sizeof(double) * (size_t)n);
            memcpy(M->rr + a, r + F->roff[tr], sizeof(double) * (size_t)(k - F->roff[tr]));
            M->rd[tr] = F->delta;
            M->rw[tr] = F->which;
        }
    }
    for (i = 0; i < F->mprior; ++i) r[F->m + i] = F->sigma * mft__cal_dev(F, th, i / F->nd, i % F->nd) / F->tau;
    return MFT_OK;
}

static void mft__cal_select(mft__cal_fit *F, int which)
{
    const mft_cal_data *d = F->d;
    int tr, i;
    F->which = which;
    F->m = 0;
    for (tr = 0; tr < d->ntrial; ++tr) {
        F->roff[tr] = F->m;
        if (F->one_spec > 0 && d->trial_spec[tr] != F->one_spec - 1) continue;
        for (i = d->trial_start[tr]; i < d->trial_start[tr + 1]; ++i) F->m += F->rset[i] == which;
    }
    F->roff[d->ntrial] = F->m;
    F->mprior = which == 0 ? F->nd * F->nspec : 0;
}

static void mft__cal_layout(mft__cal_fit *F, const int use[MFT_CAL_P_COUNT])
{
    int p;
    F->np = F->nlaw + mft__cal_nblock(F);
    for (p = 0; p < MFT_CAL_P_COUNT; ++p) {
        F->use[p] = use[p];
        F->pidx[p] = use[p] ? F->np++ : -1;
    }
}

/* Held-out blocks in time within every trial: each trial is cut into
 * blocks of max(8, n/25) rows and every fifth block (offset by the trial
 * index) is held out, never a trial's first or last block (its start
 * state and the instability a trial often ends at). The model always
 * simulates the whole trial (its state depends on the history); the
 * held-out rows only leave the training residual. Trials shorter than 20
 * rows stay in training. */
static void mft__cal_split(const mft_cal_data *d, int *rset)
{
    int tr, i;
    for (tr = 0; tr < d->ntrial; ++tr) {
        int a = d->trial_start[tr], n = d->trial_start[tr + 1] - a, L = n / 25 > 8 ? n / 25 : 8;
        int nb = (n + L - 1) / L;
        for (i = 0; i < n; ++i) {
            int b = i / L;
            rset[a + i] = n >= 20 && (b + tr) % 5 == 2 && b > 0 && b < nb - 1;
        }
    }
}

/* SD of v[0..n) about its median, robust and efficient: a start from the
 * MAD, then twice the SD of the values within 3 SD of the median, divided
 * by the SD of a unit normal truncated at +-3 (0.98658). v is overwritten
 * by |v - median|. On 8 trials of 35 samples, white or AR(1) with rho up to
 * 0.4, it halves the scatter of the noise SD estimated below against the
 * MAD alone (SD of the estimate 11-32 % -> 7-25 %). */
static double mft__cal_clipped_sd(double *v, int n)
{
    double s = mft__cal_robust_sd(v, n), ss; /* v becomes |v - median| */
    int i, it, k;
    for (it = 0; it < 2 && s > 0.0; ++it) {
        ss = 0.0;
        k = 0;
        for (i = 0; i < n; ++i)
            if (v[i] < 3.0 * s) { ss += v[i] * v[i]; ++k; }
        if (k < 2) break;
        s = sqrt(ss / k) / 0.98658;
    }
    return s;
}

/* the lags of the slow-noise fit below: the full ladder (ratio 4/3 to
 * 3/2, CALIBRATION.md section 4) for the reported floor, every second one
 * of its first ten (1, 2, 4, ..., 32: mft__cal_lag6) for the loop's */
#define MFT__CAL_NLAG 16
static const int mft__cal_lags[MFT__CAL_NLAG] = {1, 2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64, 96, 128, 192, 256};
static const int mft__cal_lag6[6] = {0, 1, 3, 5, 7, 9};

/* robust variance of the lag-L second differences d_L = r_i - 2 r_{i-L} +
 * r_{i-2L} of the rows of set `which` (dense: the residual by data row);
 * -1 with fewer than mmin; *count the differences. v: n doubles. */
static double mft__cal_lag_var(const mft__cal_fit *F, const double *dense, double *v, int L, int mmin, int *count)
{
    const mft_cal_data *d = F->d;
    int tr, i, m = 0;
    double s;
    for (tr = 0; tr < d->ntrial; ++tr)
        for (i = d->trial_start[tr] + 2 * L; i < d->trial_start[tr + 1]; ++i)
            if (F->rset[i] == F->which && F->rset[i - L] == F->which && F->rset[i - 2 * L] == F->which)
                v[m++] = dense[i] - 2.0 * dense[i - L] + dense[i - 2 * L];
    *count = m;
    if (m < mmin) return -1.0;
    s = mft__cal_clipped_sd(v, m);
    return s * s;
}

/* the 3 x 3 normal system G x = h restricted to the columns in mask (bit
 * k: column k), by the core's Cholesky solver; 0 when a pivot falls below
 * 1e-12 of its diagonal (collinear columns: at rho^L ~ 0 the AR(1) column
 * is the white one) or a value is < 0 */
static int mft__cal_lag_solve(const double G[9], const double h[3], int mask, double x[3])
{
    double A[9], b[3];
    int idx[3], n = 0, i, j, k;
    for (k = 0; k < 3; ++k) { x[k] = 0.0; if (mask >> k & 1) idx[n++] = k; }
    for (i = 0; i < n; ++i) {
        for (j = 0; j < n; ++j) A[i * n + j] = G[idx[i] * 3 + idx[j]];
        b[i] = h[idx[i]];
    }
    if (mft_cholesky_solve(n, A, b) != MFT_OK) return 0;
    for (k = 0; k < n; ++k)
        if (!(A[k * n + k] * A[k * n + k] > 1e-12 * G[idx[k] * 3 + idx[k]]) || !((x[idx[k]] = b[k]) >= 0.0)) return 0;
    return 1;
}

/* the lag-L variance of the model (CALIBRATION.md section 4), per unit of
 * each term: 2 (1 - rho^L)(3 - rho^L) for AR(1) noise of variance a, 6 for
 * white noise of variance w, L^4 for smooth misfit of curvature c */
static void mft__cal_lag_terms(int L, double rho, double g[3])
{
    double p = pow(rho, L), L2 = (double)L * L;
    g[0] = 2.0 * (1.0 - p) * (3.0 - p);
    g[1] = 6.0;
    g[2] = L2 * L2;
}

/* relative least-squares fit of the lag variances v_L by a g_L(rho) + 6 w
 * + c L^4 with a, w, c >= 0 and g_L = 2 (1 - rho^L)(3 - rho^L) (AR(1)
 * noise of variance a, white noise of variance w, smooth misfit of
 * curvature), lag j weighted by wt[j]: the subsets of the columns in masks
 * solved, the best feasible one kept (all seven: the exact non-negative
 * solution). Returns the weighted mean squared relative deviation, x =
 * (a, w, c). */
static double mft__cal_lag_fit(const double *v, const double *wt, const int *lag, int nl, double rho, const int *masks,
                               int nm, double x[3])
{
    double col[3][MFT__CAL_NLAG], G[9], h[3], best = HUGE_VAL, y[3];
    int j, k, l, q;
    for (j = 0; j < nl; ++j) {
        double g[3];
        mft__cal_lag_terms(lag[j], rho, g);
        for (k = 0; k < 3; ++k) col[k][j] = g[k] / v[j];
    }
    for (k = 0; k < 3; ++k) {
        h[k] = 0.0;
        for (j = 0; j < nl; ++j) h[k] += wt[j] * col[k][j];
        for (l = 0; l < 3; ++l) {
            G[k * 3 + l] = 0.0;
            for (j = 0; j < nl; ++j) G[k * 3 + l] += wt[j] * col[k][j] * col[l][j];
        }
    }
    x[0] = x[1] = x[2] = 0.0;
    for (q = 0; q < nm; ++q) {
        double cost = 0.0;
        if (!mft__cal_lag_solve(G, h, masks[q], y)) continue;
        for (j = 0; j < nl; ++j) {
            double e = y[0] * col[0][j] + y[1] * col[1][j] + y[2] * col[2][j] - 1.0;
            cost += wt[j] * e * e;
        }
        if (cost < best) { best = cost; memcpy(x, y, sizeof y); }
    }
    return best / nl;
}

/* relative sampling variance of the variance of m lag-L second
 * differences of AR(1) noise (variance a, correlation rho) plus white
 * noise (variance w): 2 K / m with K = 1 + 2 sum_j corr_j^2 over the
 * correlations of the difference series at separation j (Bartlett) */
static double mft__cal_lag_relvar(int L, double rho, double a, double w, int m)
{
    static const int sg[3] = {1, -2, 1};
    double c0 = 0.0, K = 1.0;
    int j, p, q, jmax = 2 * L + (int)(5.0 / (1.0 - fabs(rho)));
    for (j = 0; j < jmax && j < 3000; ++j) {
        double c = 0.0;
        for (p = 0; p < 3; ++p)
            for (q = 0; q < 3; ++q) {
                int lg = abs(j + (q - p) * L);
                c += sg[p] * sg[q] * (a * pow(rho, lg) + (lg == 0 ? w : 0.0));
            }
        if (j == 0) c0 = c;
        else K += 2.0 * (c / c0) * (c / c0);
    }
    return 2.0 * K / m;
}

/* chi-squared per degree of freedom of the fit x at rho against the
 * sampling errors of the variances (mft__cal_lag_relvar) */
static double mft__cal_lag_chi(const double *v, const int *lag, const int *cnt, int nl, double rho, const double x[3])
{
    double chi = 0.0;
    int j;
    for (j = 0; j < nl; ++j) {
        double g[3], e;
        mft__cal_lag_terms(lag[j], rho, g);
        e = (x[0] * g[0] + x[1] * g[1] + x[2] * g[2]) / v[j] - 1.0;
        chi += e * e / mft__cal_lag_relvar(lag[j], rho, x[0], x[1], cnt[j]);
    }
    return chi / (nl - 3);
}

/* slow AR(1) noise, which lags 1 and 2 cannot tell from smooth misfit (at
 * rho = 0.92 their variance ratio is 0.4 % below its value at 0.95), and
 * (full) AR(1) noise beside white noise, which pulls the lag-1
 * correlation of the sum down: the variances of d_L rise as 2 a (1 -
 * rho^L)(3 - rho^L) + 6 w towards 6 (a + w) once rho^L is small, smooth
 * misfit of curvature adds about c L^4 (CALIBRATION.md section 4).
 * full: the 16 lags of mft__cal_lags while each has 50 differences (at
 * least 8), rho on a grid over [-0.5, 0.99], a, w, c >= 0, fitted twice
 * (the second time each lag weighted by 1 / its relative sampling
 * variance at the first fit, mft__cal_lag_relvar); accepted when
 * rho is below the top, the plateau is seen (rho^L <= 0.1 at the largest
 * lag) and chi-squared per degree of freedom is at most 3. Not full (the
 * loop's floor): the six lags 1, 2, 4, ..., 32 (10 differences each),
 * w = 0, rho over [-0.5, 0.95], accepted below the top within 5 % RMS of
 * the six variances. Returns 1 when accepted: *sd the marginal SD sqrt(a
 * + w), *rho the correlation of the AR(1) process with the same marginal
 * and long-run variance (what n_eff and the drift probe need; rho for w =
 * 0). work: 2 n doubles. */
static int mft__cal_noise_slow(const mft__cal_fit *F, const double *r, double *work, int full, double *sd, double *rho)
{
    static const int mfull[7] = {1, 2, 3, 4, 5, 6, 7}, mloop[2] = {5, 1}; /* {a, c}, {a} */
    const mft_cal_data *d = F->d;
    int tr, i, j, k, nl = 0, lag[MFT__CAL_NLAG], cnt[MFT__CAL_NLAG], nlag = full ? MFT__CAL_NLAG : 6;
    int ngrid = full ? 745 : 725;
    double v[MFT__CAL_NLAG], wt[MFT__CAL_NLAG], best = HUGE_VAL, x[3], xb[3] = {0.0, 0.0, 0.0}, c, rb = 0.0, lr, sw;
    int pass;
    for (tr = 0; tr < d->ntrial; ++tr)
        for (i = d->trial_start[tr], k = F->roff[tr]; i < d->trial_start[tr + 1]; ++i)
            work[i] = F->rset[i] == F->which ? r[k++] : 0.0;
    for (j = 0; j < nlag; ++j) {
        int L = mft__cal_lags[full ? j : mft__cal_lag6[j]];
        double vj = mft__cal_lag_var(F, work, work + d->n, L, full ? 50 : 10, &cnt[nl]);
        if (!(vj > 0.0)) break;
        lag[nl] = L;
        wt[nl] = 1.0;
        v[nl++] = vj;
    }
    if (nl < (full ? 8 : 6)) return 0;
    for (pass = 0; pass < (full ? 2 : 1); ++pass) {
        if (pass) { /* again, each lag weighted by its sampling precision at the first fit */
            if (!(xb[0] + xb[1] > 0.0)) return 0;
            for (j = 0, sw = 0.0; j < nl; ++j) sw += wt[j] = 1.0 / mft__cal_lag_relvar(lag[j], rb, xb[0], xb[1], cnt[j]);
            for (j = 0; j < nl; ++j) wt[j] *= nl / sw;
        }
        best = HUGE_VAL;
        for (j = 0; j <= ngrid; ++j) {
            double cost;
            c = -0.5 + 0.002 * j;
            cost = mft__cal_lag_fit(v, wt, lag, nl, c, full ? mfull : mloop, full ? 7 : 2, x);
            if (cost < best) { best = cost; rb = c; memcpy(xb, x, sizeof x); }
        }
    }
    if (!(xb[0] + xb[1] > 0.0)) return 0;
    if (!full && (rb > 0.9499 || !(best <= 0.05 * 0.05))) return 0;
    if (full && (rb > 0.9899 || pow(rb, lag[nl - 1]) > 0.1 || !(mft__cal_lag_chi(v, lag, cnt, nl, rb, xb) <= 3.0))) return 0;
    *sd = sqrt(xb[0] + xb[1]);
    lr = (xb[0] * (1.0 + rb) / (1.0 - rb) + xb[1]) / (xb[0] + xb[1]); /* (1 + rho)/(1 - rho) */
    *rho = xb[1] > 0.0 ? (lr - 1.0) / (lr + 1.0) : rb;
    return 1;
}

/* the lag-1 and lag-2 second differences of the residual r of the rows
 * in set `which` (consecutive rows of that set only), into d1 and d2 */
static void mft__cal_d12(const mft__cal_fit *F, const double *r, double *d1, double *d2, int *n1, int *n2)
{
    const mft_cal_data *d = F->d;
    int tr, i, j;
    *n1 = *n2 = 0;
    for (tr = 0; tr < d->ntrial; ++tr) {
        int a = d->trial_start[tr], k = F->roff[tr], idx[5];
        double v[5];
        for (j = 0; j < 5; ++j) idx[j] = -9;
        for (i = a; i < d->trial_start[tr + 1]; ++i) {
            if (F->rset[i] != F->which) continue;
            for (j = 4; j > 0; --j) { idx[j] = idx[j - 1]; v[j] = v[j - 1]; }
            idx[0] = i;
            v[0] = r[k++];
            if (idx[1] == i - 1 && idx[2] == i - 2) d1[(*n1)++] = v[0] - 2.0 * v[1] + v[2];
            if (idx[4] == i - 4 && idx[2] == i - 2) d2[(*n2)++] = v[0] - 2.0 * v[2] + v[4];
        }
    }
}

/* noise SD and lag-1 correlation from the residual r of the rows in set
 * `which`. Second differences at lag 1 and 2, d1 = r_i - 2 r_{i-1} + r_{i-2} and
 * d2 = r_i - 2 r_{i-2} + r_{i-4}, which remove any misfit that is locally
 * linear in the sample index; for AR(1) noise of SD s and lag-1
 * correlation rho, var d1 = 2 s^2 (1 - rho)(3 - rho) and var d2 =
 * 2 s^2 (1 - rho^2)(3 - rho^2); their ratio fixes rho (bisection, it rises
 * monotonically), then s. The ratio flattens towards the top (1.93 at
 * rho = 0.80, 1.995 at 0.948): from rho = 0.7 on, a relative error of the
 * ratio passes to s four times over or more (d ln s / d ln q = 4.0 at 0.7,
 * 8.2 at 0.8), and its sampling scatter of a few percent moves rho by 0.1
 * and s by 15-50 %; a white part beside AR(1) noise pulls rho down.
 * There mft__cal_noise_slow decides (CALIBRATION.md section 4): full (the
 * reported floor, the verdict's), its 16-lag fit when it is accepted and
 * rho >= 0.7 by either estimate; not full (the loop's floor: the robust
 * scale, the prior rows, n_eff), its six-lag fit when rho >= 0.7 here.
 * Robust SDs (clipped, mft__cal_clipped_sd) discard the isolated jumps of
 * a misplaced snap. A correlation at the top of the bracket (0.95) the
 * lags do not fit is smooth misfit rather than noise: s is then the value
 * for white noise (the smallest noise the lag-1 differences allow), rho is
 * reported as 0.95 and the return is 1 (else 0). work: 2 n doubles. */
static int mft__cal_noise(const mft__cal_fit *F, const double *r, double *work, int full, double *sd, double *rho)
{
    const mft_cal_data *d = F->d;
    int j, n1, n2;
    double *d1 = work, *d2 = work + d->n, s1, s2, q, lo = -0.5, hi = 0.95, c = 0.0, ss, rs;
    *sd = 0.0;
    *rho = 0.0;
    mft__cal_d12(F, r, d1, d2, &n1, &n2);
    if (n1 < 10 || n2 < 10) return 0;
    s1 = mft__cal_clipped_sd(d1, n1);
    s2 = mft__cal_clipped_sd(d2, n2);
    if (!(s1 > 0.0)) return 0;
    q = s2 * s2 / (s1 * s1);
    for (j = 0; j < 60; ++j) {
        c = 0.5 * (lo + hi);
        if ((1.0 + c) * (3.0 - c * c) / (3.0 - c) < q) lo = c; else hi = c;
    }
    *rho = c;
    if ((full || c >= 0.7) && mft__cal_noise_slow(F, r, work, full, &ss, &rs) && (c >= 0.7 || rs >= 0.7)) {
        *sd = ss; /* slow noise: the lags tell */
        *rho = rs;
        return 0;
    }
    *sd = s1 / sqrt(2.0 * (1.0 - (c > 0.9499 ? 0.0 : c)) * (3.0 - (c > 0.9499 ? 0.0 : c)));
    return c > 0.9499; /* at the top of the bracket */
}

/* Ljung-Box on the AR(1)-prewhitened residual, lags 1..10, Wilson-Hilferty p. */
static double mft__cal_whiteness(const mft__cal_fit *F, const double *r, double rho)
{
    const mft_cal_data *d = F->d;
    double ac[11], den = 0.0, Q = 0.0, z, k = 9.0;
    int tr, i, L, N = 0;
    for (L = 0; L <= 10; ++L) ac[L] = 0.0;
    for (tr = 0; tr < d->ntrial; ++tr) {
        int n = F->roff[tr + 1] - F->roff[tr], o = F->roff[tr];
        double mean = 0.0;
        if (n < 12) continue;
        for (i = 1; i < n; ++i) mean += r[o + i] - rho * r[o + i - 1];
        mean /= (n - 1);
        for (i = 1; i < n; ++i) {
            double vi = r[o + i] - rho * r[o + i - 1] - mean;
            den += vi * vi;
            ++N;
            for (L = 1; L <= 10 && i - L >= 1; ++L)
                ac[L] += vi * (r[o + i - L] - rho * r[o + i - L - 1] - mean);
        }
    }
    if (N < 30 || den <= 0.0) return 1.0;
    for (L = 1; L <= 10; ++L) Q += (ac[L] / den) * (ac[L] / den) / (double)(N - L);
    Q *= (double)N * (N + 2.0);
    z = (pow(Q / k, 1.0 / 3.0) - (1.0 - 2.0 / (9.0 * k))) / sqrt(2.0 / (9.0 * k));
    return 0.5 * erfc(z / sqrt(2.0));
}

/* RMS over the selected rows and its spread over trials */
static void mft__cal_rms(const mft__cal_fit *F, const double *r, double *rms, double *sd)
{
    const mft_cal_data *d = F->d;
    double ss = 0.0, s1 = 0.0, s2 = 0.0;
    int tr, i, nt = 0;
    for (tr = 0; tr < d->ntrial; ++tr) {
        int n = F->roff[tr + 1] - F->roff[tr], o = F->roff[tr];
        double t = 0.0;
        if (n <= 0) continue;
        for (i = 0; i < n; ++i) t += r[o + i] * r[o + i];
        ss += t;
        t = sqrt(t / n);
        s1 += t;
        s2 += t * t;
        ++nt;
    }
    *rms = F->m > 0 ? sqrt(ss / F->m) : 0.0;
    *sd = nt > 1 ? sqrt(fabs(s2 - s1 * s1 / nt) / (nt - 1)) : 0.0;
}

/* does a fold of the model change its phase (closed, negative-stiffness
 * segment, open) between the states wa and wb (nf openings each): a snap,
 * or the kink where a fold enters or leaves the negative-stiffness segment
 * (under displacement control a steep stable descent there is, sampled,
 * a snap too) */
static int mft__cal_snaps(const mft_law *L, double w0, const double *wa, const double *wb, int nf)
{
    int j;
    for (j = 0; j < nf; ++j) {
        int pa = wa[j] > 0.0 ? mft_law_phase(L, wa[j] - w0) : 0, pb = wb[j] > 0.0 ? mft_law_phase(L, wb[j] - w0) : 0;
        if (pa != pb) return 1;
    }
    return 0;
}

/* The value the other branch of a snap takes at row i: the model's value
 * at row k, the nearest row across the snap, moved to row i's input x_i
 * along the line through rows k and k2 (the next row on that side, when
 * the model does not snap between them), the move no larger than the
 * branch's change between k and k2 times the rows from k to i (a noisy
 * input whose steps are small gives a slope of noise). */
static double mft__cal_branch_at(const double *y, const double *x, int i, int k, int k2, int ok2)
{
    double dy, dx, v, cap;
    if (!ok2) return y[k];
    dy = y[k] - y[k2];
    dx = x[k] - x[k2];
    if (!(dx != 0.0)) return y[k];
    v = dy / dx * (x[i] - x[k]);
    cap = fabs(dy) * (double)(i > k ? i - k : k - i);
    if (fabs(v) > cap) v = v > 0.0 ? cap : -cap;
    return y[k] + v;
}

/* Held-out residuals r (set 1, as mft__cal_resid wrote them) made blind
 * to a snap's timing where the training rows do not pin it
 * (docs/CALIBRATION.md section 4, "The held-out score at a snap"): at a
 * held-out row with only held-out rows between it and an interval in
 * which the model snaps (force control: the row beside the interval, or
 * any row of a held-out block the snap falls in; displacement control:
 * the row beside the interval only), the residual is taken against the
 * nearer of the model's value and the other branch's value at that row
 * (mft__cal_branch_at). Only the built-in CFT model (its fold openings say
 * where it snaps); wbuf: wcap doubles for the openings of one trial. */
static void mft__cal_snap_blind(const mft__cal_fit *F, const double *th, double *r, double *wbuf, size_t wcap)
{
    const mft_cal_data *d = F->d;
    int tr, i, j, nf = F->folds;
    if ((F->opt && F->opt->forward) || F->nlaw == 0 || F->which != 1) return;
    for (tr = 0; tr < d->ntrial; ++tr) {
        int a = d->trial_start[tr], n = d->trial_start[tr + 1] - a, k = F->roff[tr];
        const double *y = F->tmp, *x = F->xin + a, *w = wbuf;
        const int *hold = F->rset + a;
        mft_cft_model m;
        double w0;
        if (F->roff[tr + 1] == k || (size_t)n * nf > wcap) continue;
        if (mft__cal_model(F, th, d->trial_spec[tr], &m) != MFT_OK || m.law.nseg != 3) continue;
        if (mft__cal_sim_trial(F, th, tr, F->tmp, wbuf) != MFT_OK) continue;
        w0 = m.effect[MFT_CAL_P_REST_OFFSET];
#define MFT__CAL_SNAPS(p, q) mft__cal_snaps(&m.law, w0, w + (size_t)(p) * nf, w + (size_t)(q) * nf, nf)
        for (i = 0; i < n; ++i) {
            double e, best;
            int lo = -1, hi = -1;
            if (hold[i] != 1) continue;
            e = r[k];
            best = fabs(e);
            /* the model snapped between rows lo - 1 and lo <= i, held-out rows lo..i - 1 between */
            for (j = i; j >= 1; --j) {
                if (MFT__CAL_SNAPS(j - 1, j)) { lo = j; break; }
                if (hold[j - 1] != 1 || (F->control && j < i + 1)) break;
            }
            /* it snaps between rows hi - 1 >= i and hi, held-out rows i + 1..hi - 1 between */
            for (j = i; j + 1 < n; ++j) {
                if (MFT__CAL_SNAPS(j, j + 1)) { hi = j + 1; break; }
                if (hold[j + 1] != 1 || (F->control && j + 1 > i)) break;
            }
            if (lo >= 0) { /* the branch it left */
                int ok2 = lo > 1 && !MFT__CAL_SNAPS(lo - 2, lo - 1);
                double ea = mft__cal_branch_at(y, x, i, lo - 1, lo - 2, ok2) - F->ymeas[a + i];
                if (fabs(ea) < best) { best = fabs(ea); e = ea; }
            }
            if (hi >= 0) { /* the branch it reaches */
                int ok2 = hi + 1 < n && !MFT__CAL_SNAPS(hi, hi + 1);
                double ea = mft__cal_branch_at(y, x, i, hi, hi + 1, ok2) - F->ymeas[a + i];
                if (fabs(ea) < best) { best = fabs(ea); e = ea; }
            }
            r[k++] = e;
        }
#undef MFT__CAL_SNAPS
    }
}


/* ---- >>calibration-s10 : median over specimens, branch fits ------------- */
typedef struct mft__cal_pt { double f, w; int unit; } mft__cal_pt;

typedef struct mft__cal_s10w {
    mft__cal_pt *ext, *opn;
    int next, nopn;
    double *b1, *b1w, *b2, *b2w; /* instability bracket mid-points and widths */
    int *b1u, *b2u, nb1, nb2;
    int *b2bound;                /* 1: a b2 entry only bounds the instability */
    int nunit;
    double *scratch;             /* 2 * 64 */
} mft__cal_s10w;

static unsigned mft__cal_rand(unsigned *s)
{
    *s = *s * 1664525u + 1013904223u;
    return *s >> 8;
}
static double mft__cal_urand(unsigned *s) { return (mft__cal_rand(s) + 0.5) / 16777216.0; }

/* median curve over units (with multiplicity cnt) in nb force bins, then a
 * least-squares line w = a + c f (a = 0 when origin). Returns 0 if too few. */
static int mft__cal_branch_fit(const mft__cal_pt *pt, int np, int nunit, const int *cnt, int origin,
                               double *a, double *c, double *cond)
{
    double fmin = HUGE_VAL, fmax = -HUGE_VAL, sf = 0, sw = 0, sff = 0, sfw = 0, m = 0;
    double vals[128], fs[128], sumw[64], sumf[64];
    int num[64], b, i, u, nb = 12, distinct = 0, used = 0;
    for (u = 0; u < nunit; ++u) distinct += cnt[u] > 0;
    for (i = 0; i < np; ++i) {
        if (cnt[pt[i].unit] == 0) continue;
        if (pt[i].f < fmin) fmin = pt[i].f;
        if (pt[i].f > fmax) fmax = pt[i].f;
    }
    if (!(fmax > fmin)) return 0;
    for (b = 0; b < nb; ++b) {
        double lo = fmin + (fmax - fmin) * b / nb, hi = fmin + (fmax - fmin) * (b + 1) / nb;
        int nv = 0, present = 0;
        for (u = 0; u < nunit; ++u) { sumw[u] = sumf[u] = 0.0; num[u] = 0; }
        for (i = 0; i < np; ++i) {
            if (pt[i].f < lo || (pt[i].f >= hi && b + 1 < nb) || cnt[pt[i].unit] == 0) continue;
            sumw[pt[i].unit] += pt[i].w;
            sumf[pt[i].unit] += pt[i].f;
            num[pt[i].unit]++;
        }
        for (u = 0; u < nunit; ++u) {
            int k;
            if (!num[u]) continue;
            ++present;
            for (k = 0; k < cnt[u] && nv < 128; ++k) {
                vals[nv] = sumw[u] / num[u];
                fs[nv] = sumf[u] / num[u];
                ++nv;
            }
        }
        if (present * 2 < distinct || nv == 0) continue;
        {
            double wm = mft__cal_median(vals, nv), fm = mft__cal_median(fs, nv);
            sf += fm; sw += wm; sff += fm * fm; sfw += fm * wm; m += 1.0;
            ++used;
        }
    }
    if (origin) {
        if (used < 1 || sff <= 0.0) return 0;
        *a = 0.0;
        *c = sfw / sff;
        if (cond) *cond = 1.0;
        return 1;
    }
    if (used < 2) return 0;
    {
        double det = m * sff - sf * sf, tr = m + sff, ev1, ev2, disc;
        if (!(det > 0.0)) return 0;
        *c = (m * sfw - sf * sw) / det;
        *a = (sw - *c * sf) / m;
        disc = sqrt(fabs(tr * tr / 4.0 - det));
        ev1 = tr / 2.0 + disc;
        ev2 = tr / 2.0 - disc;
        if (cond) *cond = ev2 > 0.0 ? sqrt(ev1 / ev2) : 1e300;
    }
    return 1;
}

static double mft__cal_bracket(const double *mid, const double *wid, const int *unit, int nb,
                               int nunit, const int *cnt, unsigned *rng, double *scratch)
{
    double *per = scratch, vals[128];
    int u, i, nv = 0, k;
    (void)per;
    for (u = 0; u < nunit; ++u) {
        double s = 0.0;
        int n = 0;
        if (!cnt[u]) continue;
        for (i = 0; i < nb; ++i)
            if (unit[i] == u) {
                s += mid[i] + (rng ? (mft__cal_urand(rng) - 0.5) * wid[i] : 0.0);
                ++n;
            }
        if (!n) continue;
        for (k = 0; k < cnt[u] && nv < 128; ++k) vals[nv++] = s / n;
    }
    return nv ? mft__cal_median(vals, nv) : HUGE_VAL;
}

/* p = k1, k2, k3, l1, l2; returns 2 trilinear, 1 linear, 0 failed */
static int mft__cal_s10_eval(const mft__cal_s10w *S, const int *cnt, unsigned *rng, double p[5],
                             double *f1o, double *f2o, double *cond)
{
    double a, c1, ws, c3, f1, f2;
    if (!mft__cal_branch_fit(S->ext, S->next, S->nunit, cnt, 1, &a, &c1, NULL) || !(c1 > 0.0))
        return 0;
    p[0] = 1.0 / c1;
    if (S->nb1 == 0 || S->nopn == 0) { p[1] = p[2] = p[3] = p[4] = 0.0; return 1; }
    if (!mft__cal_branch_fit(S->opn, S->nopn, S->nunit, cnt, 0, &ws, &c3, cond) || !(c3 > 0.0))
        return 0;
    f1 = mft__cal_bracket(S->b1, S->b1w, S->b1u, S->nb1, S->nunit, cnt, rng, S->scratch);
    f2 = mft__cal_bracket(S->b2, S->b2w, S->b2u, S->nb2, S->nunit, cnt, rng, S->scratch);
    if (f1 == HUGE_VAL || f2 == HUGE_VAL) return 0;
    p[2] = 1.0 / c3;
    p[3] = f1 * c1;
    p[4] = ws + c3 * f2;
    if (!(p[4] > p[3])) return 0;
    p[1] = (f2 - f1) / (p[4] - p[3]);
    *f1o = f1;
    *f2o = f2;
    return 2;
}

/* Trials that start open (the S10 contraction branch: recorded from the
 * open state at F ~ 0 down to the closing instability). A trial starts open
 * when its first closing jump comes before any opening jump, or, with no
 * snap in it, when its first u lies above the lowest first u of all trials
 * by more than half the largest opening jump seen (its folds are already
 * open). Jumps as below: larger than 0.4 x the trial's u range / folds. */
static void mft__cal_s10_open_starts(const mft_cal_data *d, double nf, int *open0)
{
    const double *u = d->col[MFT_CAL_COL_U];
    double jopen = 0.0, ufirst = HUGE_VAL;
    int tr, i;
    for (tr = 0; tr < d->ntrial; ++tr) {
        int a0 = d->trial_start[tr], a1 = d->trial_start[tr + 1], first = 0;
        double umin = HUGE_VAL, umax = -HUGE_VAL, thr;
        for (i = a0; i < a1; ++i) {
            if (u[i] < umin) umin = u[i];
            if (u[i] > umax) umax = u[i];
        }
        thr = 0.4 * (umax - umin) / nf;
        for (i = a0 + 1; i < a1 && !first; ++i) {
            double du = u[i] - u[i - 1];
            if (fabs(du) > thr) first = du > 0.0 ? 1 : -1;
            if (du > jopen && du > thr) jopen = du;
        }
        for (; i < a1; ++i) if (u[i] - u[i - 1] > thr && u[i] - u[i - 1] > jopen) jopen = u[i] - u[i - 1];
        if (a1 > a0 && u[a0] < ufirst) ufirst = u[a0];
        open0[tr] = first == 0 ? 2 : first < 0; /* 2: no snap, decided below */
    }
    for (tr = 0; tr < d->ntrial; ++tr)
        if (open0[tr] == 2) {
            int a0 = d->trial_start[tr];
            open0[tr] = jopen > 0.0 && d->trial_start[tr + 1] > a0 && u[a0] - ufirst > 0.5 * jopen;
        }
}

/* A trial that starts open: its settled samples up to the first closing
 * jump are open-branch points; the jump brackets the closing instability
 * (measured), or, with none, the lowest force held open bounds it. */
static void mft__cal_s10_open_trial(mft__cal_s10w *S, const double *F, const double *u, int a0, int a1,
                                    int unit, double Lc, double nf)
{
    double umin = HUGE_VAL, umax = -HUGE_VAL, thr, fhi = HUGE_VAL, step = 0.0;
    int i, i2 = -1;
    for (i = a0; i < a1; ++i) {
        if (u[i] < umin) umin = u[i];
        if (u[i] > umax) umax = u[i];
    }
    thr = 0.4 * (umax - umin) / nf;
    for (i = a0 + 1; i < a1; ++i) if (u[i] - u[i - 1] < -thr) { i2 = i; break; }
    for (i = a0; i < (i2 >= 0 ? i2 : a1); ++i) {
        int settled = i + 1 >= a1 || F[i + 1] != F[i];
        if (F[i] < fhi) fhi = F[i];
        if (i > a0 && fabs(F[i] - F[i - 1]) > step) step = fabs(F[i] - F[i - 1]);
        if (settled) {
            S->opn[S->nopn].f = F[i] / Lc;
            S->opn[S->nopn].w = u[i] / nf;
            S->opn[S->nopn].unit = unit;
            S->nopn++;
        }
    }
    if (fhi == HUGE_VAL) return;
    if (i2 >= 0) {
        S->b2[S->nb2] = 0.5 * (fhi + F[i2]) / Lc;
        S->b2w[S->nb2] = fabs(fhi - F[i2]) / Lc;
        S->b2bound[S->nb2] = 0;
    } else {
        S->b2[S->nb2] = (fhi - 0.5 * step) / Lc;
        S->b2w[S->nb2] = step / Lc;
        S->b2bound[S->nb2] = 1;
    }
    S->b2u[S->nb2++] = unit;
}

/* Where some trial measured the closing instability, the trials that only
 * bound it (they ended open: "below the lowest force held open", a bound
 * that may lie far above the measured value) are left out of the median.
 * Returns 1 when only bounds remain (the SI's f2 is then a bound). */
static int mft__cal_s10_drop_bounds(mft__cal_s10w *S)
{
    int i, j = 0, measured = 0;
    for (i = 0; i < S->nb2; ++i) measured += !S->b2bound[i];
    if (!measured) return S->nb2 > 0;
    for (i = 0; i < S->nb2; ++i)
        if (!S->b2bound[i]) {
            S->b2[j] = S->b2[i]; S->b2w[j] = S->b2w[i]; S->b2u[j] = S->b2u[i]; S->b2bound[j] = 0;
            ++j;
        }
    S->nb2 = j;
    return 0;
}

static int mft__cal_s10(const mft_cal_data *d, const mft_cal_opts *opt, mft_cal_report *rep,
                        void *ctx)
{
    const double *F = d->col[MFT_CAL_COL_F], *u = d->col[MFT_CAL_COL_U];
    double Lc = 2.0 * MFT__PI * d->R, nf = (double)d->folds;
    mft__cal_s10w S;
    int tr, i, unit_is_spec = d->nspec >= 3, cnt[64], b, B, kind, nok = 0, *open0s;
    double *mem, p[5], f1 = 0, f2 = 0, cond = 1.0, sum[5], sxy[25];
    unsigned rng = opt->seed ? opt->seed : 12345u;
    memset(&S, 0, sizeof S);
    S.nunit = unit_is_spec ? d->nspec : (d->ntrial < 64 ? d->ntrial : 64);
    if (S.nunit > 64) S.nunit = 64;
    mem = (double *)MFT_MALLOC(sizeof(double) * (6 * (size_t)d->n + 8 * (size_t)d->ntrial + 256), ctx);
    if (!mem) return MFT_ERR_NOMEM;
    S.ext = (mft__cal_pt *)mem;
    S.opn = S.ext + d->n;
    S.b1 = mem + 6 * (size_t)d->n;
    S.b1w = S.b1 + d->ntrial;
    S.b2 = S.b1w + d->ntrial;
    S.b2w = S.b2 + d->ntrial;
    S.b1u = (int *)(S.b2w + d->ntrial);
    S.b2u = S.b1u + 2 * d->ntrial;
    S.scratch = S.b2w + 4 * d->ntrial;
    open0s = S.b1u + d->ntrial; /* the second halves of b1u, b2u: never bracket entries */
    S.b2bound = S.b2u + d->ntrial;
    mft__cal_s10_open_starts(d, nf, open0s);
    for (tr = 0; tr < d->ntrial; ++tr) {
        int a0 = d->trial_start[tr], a1 = d->trial_start[tr + 1], unit, i1 = -1, i2 = -1;
        double umin = HUGE_VAL, umax = -HUGE_VAL, jump = 0.0, jthr, flo = -HUGE_VAL, fhi2 = HUGE_VAL;
        int ilast = -1, open0 = open0s[tr];
        unit = unit_is_spec ? d->trial_spec[tr] : tr;
        if (unit >= 64) continue;
        if (open0) { /* the open branch from the first sample to the closing snap */
            mft__cal_s10_open_trial(&S, F, u, a0, a1, unit, Lc, nf);
            continue;
        }
        for (i = a0; i < a1; ++i) {
            if (u[i] < umin) umin = u[i];
            if (u[i] > umax) umax = u[i];
            if (i > a0 && u[i] - u[i - 1] > jump) jump = u[i] - u[i - 1];
        }
        /* snaps: sample-to-sample jumps larger than a quarter of the largest
         * one, when that is at least 0.4 x range / folds (one fold's snap) */
        jthr = 0.25 * jump;
        if (jump > 0.4 * (umax - umin) / nf) {
            for (i = a0 + 1; i < a1; ++i) if (u[i] - u[i - 1] > jthr) { i1 = i; break; }
            for (i = i1 + 1; i1 >= 0 && i < a1; ++i) if (u[i] - u[i - 1] < -jthr) { i2 = i; break; }
            ilast = i1;
            for (i = i1 + 1; i < (i2 >= 0 ? i2 : a1); ++i) if (u[i] - u[i - 1] > jthr) ilast = i;
        }
        for (i = a0; i < (i1 >= 0 ? i1 : a1); ++i) {
            int settled = i + 1 >= a1 || F[i + 1] != F[i];
            if (i1 >= 0 && F[i] > flo) flo = F[i];
            if (i1 < 0 && i > a0 && F[i] < F[i - 1] - 1e-12) break; /* first loading only */
            if (settled && F[i] >= 0.0) {
                S.ext[S.next].f = F[i] / Lc;
                S.ext[S.next].w = u[i] / nf;
                S.ext[S.next].unit = unit;
                S.next++;
            }
        }
        if (i1 < 0) continue;
        S.b1[S.nb1] = 0.5 * (flo + F[i1]) / Lc;
        S.b1w[S.nb1] = fabs(F[i1] - flo) / Lc;
        S.b1u[S.nb1++] = unit;
        for (i = ilast + 1; i < (i2 >= 0 ? i2 : a1); ++i) {
            int settled = i + 1 >= a1 || F[i + 1] != F[i];
            if (F[i] < fhi2) fhi2 = F[i];
            if (settled) {
                S.opn[S.nopn].f = F[i] / Lc;
                S.opn[S.nopn].w = u[i] / nf;
                S.opn[S.nopn].unit = unit;
                S.nopn++;
            }
        }
        if (i2 >= 0) {
            S.b2[S.nb2] = 0.5 * (fhi2 + F[i2]) / Lc;
            S.b2w[S.nb2] = fabs(fhi2 - F[i2]) / Lc;
            S.b2bound[S.nb2] = 0;
            S.b2u[S.nb2++] = unit;
        } else if (fhi2 < HUGE_VAL) {
            /* never closed again: the contraction instability lies below the
             * lowest force held open; one force step below it is used */
            double wf = fabs(F[i1] - flo);
            S.b2[S.nb2] = (fhi2 - 0.5 * wf) / Lc;
            S.b2w[S.nb2] = wf / Lc;
            S.b2bound[S.nb2] = 1;
            S.b2u[S.nb2++] = unit;
        }
    }
    rep->s10_f2_bound = mft__cal_s10_drop_bounds(&S);
    if (S.nb2 == 0) S.nb1 = 0; /* no open branch seen: linear law */
    for (i = 0; i < S.nunit; ++i) cnt[i] = 1;
    kind = mft__cal_s10_eval(&S, cnt, NULL, p, &f1, &f2, &cond);
    rep->s10_units = S.nunit;
    if (!kind) { MFT_FREE(mem, ctx); return MFT_ERR_PARSE; }
    rep->s10_ok = 1;
    rep->s10_trilinear = kind == 2;
    rep->s10_cond = cond;
    rep->s10_f1 = f1;
    rep->s10_f2 = f2;
    for (i = 0; i < 5; ++i) rep->s10_p[i] = p[i];
    if (kind == 2) {
        double k[3], br[2];
        k[0] = p[0]; k[1] = p[1]; k[2] = p[2]; br[0] = p[3]; br[1] = p[4];
        if (mft_law_trilinear(&rep->s10_law, k, br) != MFT_OK) rep->s10_ok = 0;
    } else (void)mft_law_linear(&rep->s10_law, p[0]);
    /* bootstrap over units (specimens, or trials when fewer than 3 specimens) */
    B = opt->bootstrap > 0 ? opt->bootstrap : 200;
    for (i = 0; i < 5; ++i) sum[i] = 0.0;
    for (i = 0; i < 25; ++i) sxy[i] = 0.0;
    for (b = 0; b < B && S.nunit >= 3; ++b) {
        double q[5], g1, g2, cc;
        int j, k;
        for (j = 0; j < S.nunit; ++j) cnt[j] = 0;
        for (j = 0; j < S.nunit; ++j) cnt[mft__cal_rand(&rng) % (unsigned)S.nunit]++;
        if (mft__cal_s10_eval(&S, cnt, &rng, q, &g1, &g2, &cc) != kind) continue;
        ++nok;
        for (j = 0; j < 5; ++j) {
            sum[j] += q[j];
            for (k = 0; k < 5; ++k) sxy[j * 5 + k] += q[j] * q[k];
        }
    }
    for (i = 0; i < 25; ++i) rep->s10_cov[i] = 0.0;
    if (nok >= 10) {
        int j, k;
        double work[2 * 25 + 10], pv[25], cc;
        for (j = 0; j < 5; ++j)
            for (k = 0; k < 5; ++k)
                rep->s10_cov[j * 5 + k] = (sxy[j * 5 + k] - sum[j] * sum[k] / nok) / (nok - 1);
        for (j = 0; j < 5; ++j) rep->s10_sd[j] = sqrt(fabs(rep->s10_cov[j * 5 + j]));
        rep->s10_rank = mft__cal_pinv(rep->s10_cov, kind == 2 ? 5 : 1, pv, &cc, work);
    } else {
        for (i = 0; i < 5; ++i) rep->s10_sd[i] = -1.0;
        rep->s10_rank = 0;
    }
    MFT_FREE(mem, ctx);
    return MFT_OK;
}


/* ---- >>calibration-start : start values under displacement control ----- */
/* The S10 recipe reads force-controlled branches. Under displacement
 * control the start is read off the first sawtooth of every trial that
 * rises on the closed branch (from F = 0, or from a tension below the
 * peak when the crosshead zero is off the tube's rest): k1 from the rising
 * part, f1 at the first peak, f2 at the valley after it, l2 from the
 * crosshead travel between them (the other folds unload meanwhile), k3
 * from the slope after the valley; the median over trials. It is only a
 * start: the fit moves all five. Returns 5 (trilinear), 1 (linear: no peak
 * seen) or 0. */
static double mft__cal_slope(const double *x, const double *y, int a, int b)
{
    double sx = 0, sy = 0, sxx = 0, sxy = 0, n = 0, det;
    int i;
    for (i = a; i < b; ++i) { sx += x[i]; sy += y[i]; sxx += x[i] * x[i]; sxy += x[i] * y[i]; n += 1.0; }
    det = n * sxx - sx * sx;
    return n >= 2 && det > 0.0 ? (n * sxy - sx * sy) / det : 0.0;
}

static int mft__cal_start_disp(const mft_cal_data *d, double *work, double th[5])
{
    const double *F = d->col[MFT_CAL_COL_F], *x = d->col[MFT_CAL_COL_U];
    double Lc = 2.0 * MFT__PI * d->R, nf = (double)d->folds, *v[5];
    int tr, k, cnt[5] = {0, 0, 0, 0, 0}, nt = d->ntrial;
    for (k = 0; k < 5; ++k) v[k] = work + (size_t)k * nt;
    for (tr = 0; tr < nt; ++tr) {
        int a = d->trial_start[tr], b = d->trial_start[tr + 1], i, ip = a, im, i1, i3;
        double M = F[a], k1, s, Fm, l1, l2, f1, f2, k3 = 0.0, c3, Mt = F[a];
        if (b - a < 8) continue;
        for (i = a; i < b; ++i) if (F[i] > Mt) Mt = F[i];
        /* the first peak: a drop by 30 % of the rise, once the rise is a
         * third of the trial's (noise on an initial hold is no peak) */
        for (i = a; i < b; ++i) {
            if (F[i] > M) { M = F[i]; ip = i; }
            else if (M - F[a] > 0.33 * (Mt - F[a]) && F[i] < M - 0.3 * (M - F[a])) break;
        }
        if (!(M > 0.0) || F[a] < -0.2 * M || F[a] > 0.7 * M) continue;
        for (i1 = a; i1 < ip && F[i1] < 0.8 * M; ++i1) {}
        s = mft__cal_slope(x, F, a, i1 > a + 2 ? i1 : ip + 1);
        if (!(s > 0.0)) continue;
        k1 = s * nf / Lc;
        v[0][cnt[0]++] = k1;
        if (i >= b) continue; /* no drop: linear as far as these data go */
        Fm = F[i];
        for (im = i; i < b; ++i) {
            if (F[i] < Fm) { Fm = F[i]; im = i; }
            else if (F[i] > Fm + 0.5 * (M - Fm)) break;
        }
        f1 = M / Lc;
        f2 = Fm / Lc;
        l1 = f1 / k1;
        l2 = l1 + (x[im] - x[ip]) + (nf - 1.0) * (M - Fm) / (Lc * k1);
        for (i3 = im + 1; i3 < b && F[i3] < Fm + 0.5 * (M - Fm); ++i3) {}
        s = mft__cal_slope(x, F, im, i3);
        if (s > 0.0) {
            c3 = 1.0 / s - (nf - 1.0) / (Lc * k1);
            if (c3 > 0.0) k3 = 1.0 / (Lc * c3);
        }
        if (!(k3 > 0.0) || k3 > 10.0 * k1) k3 = 0.67 * k1;
        if (!(l2 > l1)) continue;
        v[1][cnt[1]++] = f1;
        v[2][cnt[2]++] = k3;
        v[3][cnt[3]++] = l2 - f2 / k3;
        v[4][cnt[4]++] = f2;
    }
    if (cnt[0] == 0) return 0;
    for (k = 0; k < 5; ++k) th[k] = mft__cal_median(v[k], cnt[k]);
    if (cnt[1] == 0) return 1;
    return 5;
}


/* A start read off the (force, displacement) cloud, whatever the protocol:
 * per fold f = F / (2 pi R), w = u / n; the closed branch is the lower
 * band (w < wmax / 4, f > 0: k1 by least squares through the origin, f1
 * its largest force), the open branch the upper band (w > 0.6 wmax: a
 * line w = ws + f / k3, f2 its smallest force). Only a start: a trial
 * that never reaches a band leaves its values to the fit. Returns 5, 1
 * (no open band) or 0. */
static int mft__cal_start_cloud(const mft_cal_data *d, double th[5])
{
    const double *F = d->col[MFT_CAL_COL_F], *u = d->col[MFT_CAL_COL_U];
    double Lc = 2.0 * MFT__PI * d->R, nf = (double)d->folds, wmax = 0.0, sff = 0, sfw = 0, f1 = 0.0;
    double sx = 0, sy = 0, sxx = 0, sxy = 0, cnt = 0, f2 = HUGE_VAL, k1, k3, ws, det;
    int i;
    for (i = 0; i < d->n; ++i) if (u[i] / nf > wmax) wmax = u[i] / nf;
    if (!(wmax > 0.0)) return 0;
    for (i = 0; i < d->n; ++i) {
        double f = F[i] / Lc, w = u[i] / nf;
        if (w < 0.25 * wmax && f > 0.0) { sff += f * f; sfw += f * w; if (f > f1) f1 = f; }
        if (w > 0.6 * wmax) { sx += f; sy += w; sxx += f * f; sxy += f * w; cnt += 1.0; if (f < f2) f2 = f; }
    }
    if (!(sfw > 0.0)) return 0;
    k1 = sff / sfw;
    th[0] = k1;
    if (cnt < 3.0 || wmax < 2.0 * f1 / k1) return 1;
    det = cnt * sxx - sx * sx;
    k3 = det > 0.0 && cnt * sxy - sx * sy > 0.0 ? det / (cnt * sxy - sx * sy) : 0.67 * k1;
    if (!(k3 > 0.05 * k1 && k3 < 20.0 * k1)) k3 = 0.67 * k1;
    ws = (sy - sx / k3) / cnt;
    if (!(f1 > 0.0)) f1 = 0.15 * k1 * ws;
    if (!(f2 < f1 - 0.2 * f1)) f2 = f1 - 0.2 * k1 * ws;
    if (!(ws + f2 / k3 > 1.2 * f1 / k1)) return 1;
    th[1] = f1;
    th[2] = k3;
    th[3] = ws;
    th[4] = f2;
    return 5;
}

/* A start when no sample lies on the closed branch under tension (every
 * trial starts open and stays at F <= 0, closing into fold contact): the
 * open band as mft__cal_start_cloud reads it (w > 0.6 wmax: the line w =
 * ws + f / k3, f2 its smallest force). The closed branch is then seen in
 * contact only, where k1 and f1 move no prediction: they start at a
 * stiffer closed branch, k1 = 1.5 k3, and l1 = 0.15 l2, above every force
 * of the data; the fit reports what the data fix. Returns 5, or 0 (no
 * open band). */
static int mft__cal_start_open(const mft_cal_data *d, double th[5])
{
    const double *F = d->col[MFT_CAL_COL_F], *u = d->col[MFT_CAL_COL_U];
    double Lc = 2.0 * MFT__PI * d->R, nf = (double)d->folds, wmax = 0.0, fmax = 0.0, f2 = HUGE_VAL;
    double sx = 0, sy = 0, sxx = 0, sxy = 0, cnt = 0, det, k3, ws, l2;
    int i;
    for (i = 0; i < d->n; ++i) {
        if (u[i] / nf > wmax) wmax = u[i] / nf;
        if (F[i] / Lc > fmax) fmax = F[i] / Lc;
    }
    for (i = 0; i < d->n && wmax > 0.0; ++i) {
        double f = F[i] / Lc, w = u[i] / nf;
        if (w > 0.6 * wmax) { sx += f; sy += w; sxx += f * f; sxy += f * w; cnt += 1.0; if (f < f2) f2 = f; }
    }
    det = cnt * sxx - sx * sx;
    if (cnt < 3.0 || !(det > 0.0) || !(cnt * sxy - sx * sy > 0.0)) return 0;
    k3 = det / (cnt * sxy - sx * sy);
    ws = (sy - sx / k3) / cnt;
    l2 = ws + f2 / k3;
    if (!(k3 > 0.0) || !(l2 > 0.0) || !(f2 < 0.15 * 1.5 * k3 * l2) || !(fmax < 0.15 * 1.5 * k3 * l2)) return 0;
    th[0] = 1.5 * k3;
    th[1] = 0.15 * th[0] * l2;
    th[2] = k3;
    th[3] = ws;
    th[4] = f2;
    return 5;
}

/* ---- >>calibration-loop : residual analysis and effect selection -------- */
MFT__DEF mft_cal_opts mft_cal_opts_default(void)
{
    mft_cal_opts o;
    memset(&o, 0, sizeof o);
    o.max_rounds = 3;
    o.screen = MFT_CAL_EFFECT_COUNT;
    o.max_iter = 20;
    o.min_gain = 0.05;
    o.bootstrap = 200;
    o.seed = 12345u;
    o.huber = 3.0;
    return o;
}

static const int mft__cal_eff_param[MFT_CAL_EFFECT_COUNT] = {
    MFT_CAL_P_DAMPING, MFT_CAL_P_FRICTION, MFT_CAL_P_WEIGHT, MFT_CAL_P_REST_OFFSET,
    MFT_CAL_P_COMPLIANCE, MFT_CAL_P_CREEP_K, MFT_CAL_P_SENSOR_OFFSET};
static const char *const mft__cal_pnames[MFT_CAL_P_COUNT] = {
    "damping_c", "friction_Ff", "gravity_W", "rest_offset_w0", "compliance_C",
    "creep_kv", "creep_ln_tau", "sensor_offset_d0"};

/* experiment that separates two effects */
static const char *mft__cal_separate(int a, int b)
{
    int lo = a < b ? a : b, hi = a < b ? b : a;
    if (lo == MFT_CAL_DAMPING && hi == MFT_CAL_CREEP)
        return "hold the force constant for several time constants: creep keeps relaxing with an instantaneous elastic part, damping has none";
    if (lo == MFT_CAL_DAMPING && hi == MFT_CAL_FRICTION)
        return "repeat the cycle at rates a decade apart: viscous hysteresis scales with rate, friction does not";
    if (lo == MFT_CAL_FRICTION && hi == MFT_CAL_CREEP)
        return "cycle at very slow and very fast rates: creep hysteresis vanishes at both extremes, friction does not";
    if (hi == MFT_CAL_GRAVITY || lo == MFT_CAL_GRAVITY)
        return "test the tube inverted (free end up) or horizontal: the gravity term changes sign or vanishes";
    if (lo == MFT_CAL_REST_OFFSET && hi == MFT_CAL_SENSOR_OFFSET)
        return "compress the tube into full fold contact: a rest offset vanishes in contact, a sensor offset does not";
    if (lo == MFT_CAL_REST_OFFSET || hi == MFT_CAL_COMPLIANCE || lo == MFT_CAL_COMPLIANCE)
        return "test tubes with different fold counts, or a rigid dummy in the clamp: fold terms scale with the fold count, the series spring does not";
    return "add load reversals, force holds and compression into fold contact, at two rates a decade apart";
}


typedef struct mft__cal_run {
    mft__cal_fit F;
    double nom[MFT_CAL_P_COUNT], step_nom[MFT_CAL_P_COUNT];
    double ratio, rho, noise_ref, dtm;
    int ntau;                  /* octaves of the creep time from dtm to the
                                  longest trial (starts of its fit, 1..7)   */
    double d0_data;            /* sensor offset read off the data (u at F =
                                  0 on the closed branch, see
                                  mft__cal_offset_start), 0 if none        */
    double fscan;              /* scan step for the instability forces [N/mm] */
    double *r, *rb, *J, *th_tmp, *rt, *jtj, *pm, *work, *cov, *ccov, *cth;
    double *rcov;              /* covariance of the current model refitted
                                  from a candidate's law (mft__cal_round)   */
    int npmax, rows;
    void *ctx;
    int max_iter;
    int nstart;                /* start laws (S10, the data cloud, ...)     */
    double start[3][5];
    int nomem;                 /* an allocation failed somewhere a candidate
                                  could otherwise just be dropped: the run
                                  reports MFT_ERR_NOMEM instead of a result */
    double comply_corr;        /* largest |corr(C, k1 or k3)| of the last
                                  compliance fit (candidate or in the model),
                                  0 if none: near 1, C and the law
                                  stiffnesses are one direction of the fit */
    double comply_rms;         /* held-out RMS of that candidate, -1 if none */
    double comply_cur;         /* and of the model it was tried against     */
    double comply_C;           /* its C [mm/N]                              */
    double huber;              /* mft_cal_opts.huber                        */
    double hbeta;              /* E chi(Z) of that pseudo-Huber, Z ~ N(0,1)  */
    mft__cal_memo memo;        /* F.memo: in the block of mft__cal_alloc    */
} mft__cal_run;

/* chi(x) = x rho'(x) - rho(x) = c^2 (1 - 1/sqrt(1 + (x/c)^2)) of the
 * pseudo-Huber function rho(x) = c^2 (sqrt(1 + (x/c)^2) - 1) with constant
 * c; E chi(Z) for a unit normal Z (Simpson's rule on [-10, 10]) */
static double mft__cal_chi(double x, double c) { return c * c * (1.0 - 1.0 / sqrt(1.0 + x * x / (c * c))); }
static double mft__cal_hbeta(double c)
{
    int i, n = 2000;
    double h = 20.0 / n, sum = 0.0;
    for (i = 0; i <= n; ++i) {
        double z = -10.0 + i * h, w = i == 0 || i == n ? 1.0 : (i % 2 ? 4.0 : 2.0);
        sum += w * mft__cal_chi(z, c) * exp(-0.5 * z * z);
    }
    return sum * h / 3.0 / sqrt(2.0 * MFT__PI);
}

/* The robust scale of the residuals r[0..m): the s with mean chi(r_i/s) =
 * E chi(Z), the scale that minimises Huber's objective with a concurrent
 * scale, sum_i s rho(r_i/s) + m E chi(Z) s. It is the SD for normal
 * residuals; a few large ones (samples beside a misplaced snap) raise it
 * by a bounded amount. Scale-equivariant (r times a gives s times a) and
 * set by the residuals alone: models whose misfits differ in kind are
 * ranked on one footing, with no scale fixed beforehand (a Huber loss at
 * a fixed scale ranks "a few large residuals" against "many small ones"
 * by that scale). Fixed-point iteration s^2 <- s^2 mean chi(r/s) / E chi
 * from the RMS (monotone: chi(x)/x^2 decreases). */
static double mft__cal_mscale(const mft__cal_run *R, const double *r, int m)
{
    double s2 = 0.0, c = R->huber;
    int i, it;
    if (m <= 0) return HUGE_VAL;
    for (i = 0; i < m; ++i) s2 += r[i] * r[i];
    s2 /= m;
    for (it = 0; it < 60 && s2 > 0.0; ++it) {
        double sum = 0.0, s = sqrt(s2), nx;
        for (i = 0; i < m; ++i) sum += mft__cal_chi(r[i] / s, c);
        nx = s2 * sum / (m * R->hbeta);
        if (fabs(nx - s2) <= 1e-10 * s2) { s2 = nx; break; }
        s2 = nx;
    }
    return sqrt(s2);
}

/* what separates a series compliance from softer folds */
static const char mft__cal_comply_sep[] =
    "a stiffness-free reference test of the machine, or trials that reach the snaps";

/* largest |correlation| of the compliance parameter with k1 or k3 in the
 * covariance cov of fit f; 0 if f has no compliance or no law stiffness */
static double mft__cal_comply_corr(const mft__cal_fit *f, const double *cov)
{
    int q, j, k, np = f->np, law[2] = {0, 2};
    double best = 0.0;
    if (!f->use[MFT_CAL_P_COMPLIANCE] || f->nlaw < 1) return 0.0;
    q = f->pidx[MFT_CAL_P_COMPLIANCE];
    for (k = 0; k < (f->nlaw == 5 ? 2 : 1); ++k) {
        double vq = cov[q * np + q], vj, c;
        j = law[k];
        vj = cov[j * np + j];
        if (!(vq > 0.0) || !(vj > 0.0)) continue;
        c = fabs(cov[q * np + j]) / sqrt(vq * vj);
        if (mft__finite(c) && c > best) best = c;
    }
    return best;
}

static void mft__cal_steps(const mft__cal_run *R, const mft__cal_fit *F, const double *th, double *step)
{
    int i, p, nb = F->nlaw + mft__cal_nblock(F);
    for (i = 0; i < F->nlaw; ++i) step[i] = 1e-4 * (fabs(th[i]) > 1e-3 ? fabs(th[i]) : 1e-3);
    for (i = F->nlaw; i < nb; ++i) {
        int p = (i - F->nlaw) % (F->nd ? F->nd : 1), s = (i - F->nlaw) / (F->nd ? F->nd : 1);
        step[i] = F->nlaw ? 1e-3 : 1e-4;
        if (mft__cal_scanned(F, p) || s == F->nspec - 1) step[i] = 0.0; /* scanned, or implied */
    }
    if (F->nlaw == 5 && F->control == 0) step[1] = step[4] = 0.0; /* instability forces: scanned */
    if (F->nlaw == 5 && F->control == 0 && (F->use[MFT_CAL_P_DAMPING] || F->use[MFT_CAL_P_CREEP_K])) {
        /* with a rate effect the snap time, hence the RSS, varies smoothly
         * with the instability forces: LM moves them too */
        if (F->nd == 5)
            for (i = 0; i < F->nspec; ++i) step[5 + 5 * i + 1] = step[5 + 5 * i + 4] = 1e-4;
        else {
            step[1] = 1e-4 * fabs(th[1]) + 1e-7;
            step[4] = 1e-4 * fabs(th[4]) + 1e-7;
        }
    }
    for (p = 0; p < MFT_CAL_P_COUNT; ++p)
        if (F->use[p]) {
            double v = fabs(th[F->pidx[p]]), s = R->step_nom[p];
            step[F->pidx[p]] = p == MFT_CAL_P_CREEP_TAU ? 1e-3 : 1e-3 * (v > s ? v : s);
        }
}

/* copy theta between layouts; parameters new in `to` get their start values */
static void mft__cal_map(const mft__cal_fit *from, const double *tf, const mft__cal_fit *to,
                         double *tt, const double *init)
{
    int i, p;
    for (i = 0; i < to->nlaw + mft__cal_nblock(to); ++i) tt[i] = tf[i];
    for (p = 0; p < MFT_CAL_P_COUNT; ++p)
        if (to->use[p]) tt[to->pidx[p]] = from->use[p] ? tf[from->pidx[p]] : init[p];
}

/* predictions of specimen sp's trials at th into the cache */
static void mft__cal_refresh(mft__cal_fit *F, const double *th, int q)
{
    int tr;
    for (tr = 0; tr < F->d->ntrial; ++tr)
        if (mft__cal_moves(F, q, tr) && F->roff[tr + 1] > F->roff[tr])
            (void)mft__cal_sim_trial(F, th, tr, F->pred + F->d->trial_start[tr], NULL);
}

static double mft__cal_obj(mft__cal_run *R, mft__cal_fit *F, double *th, int changed)
{
    return mft__cal_resid(F, th, changed, R->rb) == MFT_OK ? mft__cal_dot(R->rb, R->rb, F->m + F->mprior) : HUGE_VAL;
}

/* the robust objective of th: the robust scale (mft__cal_mscale) of its
 * training residual in the measured channel (the data rows of the
 * selection of F); it ranks the laws and compliances of the compliance
 * profile (mft__cal_comply_scan) */
static double mft__cal_robj(mft__cal_run *R, mft__cal_fit *F, const double *th)
{
    double dl = F->delta, v = HUGE_VAL;
    F->delta = 0.0;
    if (mft__cal_resid(F, th, -1, R->rb) == MFT_OK) v = mft__cal_mscale(R, R->rb, F->m);
    F->delta = dl;
    return v;
}

/* the pseudo-Huber scale at the noise floor (the LM fits of a stage and the
 * screen of a candidate against the current model: one scale for both) */
static double mft__cal_nscale(const mft__cal_run *R)
{
    return R->huber * (R->noise_ref > 0.0 ? R->noise_ref : 1e-3);
}

/* Scan theta[q] in steps h and move it to the centre of the lowest-RSS
 * plateau (the RSS is piecewise constant in an instability force between
 * force levels). A specimen's parameter re-simulates that specimen only.
 * Returns the plateau width, negated when the plateau reaches the edge of
 * the last scan window (the data bound the value from one side only, or
 * not at all: a specimen that never snaps there). */
/* the objective at th with th[q] = x, from seen (the values already
 * evaluated in this scan: a window that does not move, or moves by whole
 * steps, meets the same points again) or evaluated and added */
typedef struct mft__cal_seen { double x[6 * 13], v[6 * 13]; int n; } mft__cal_seen;
static double mft__cal_obj_seen(mft__cal_run *R, mft__cal_fit *F, double *th, int q, double x, int ch,
                                mft__cal_seen *S)
{
    int i;
    for (i = 0; i < S->n; ++i)
        if (memcmp(&S->x[i], &x, sizeof x) == 0) return S->v[i];
    th[q] = x;
    S->x[S->n] = x;
    return S->v[S->n++] = mft__cal_obj(R, F, th, ch);
}

static double mft__cal_scan(mft__cal_run *R, mft__cal_fit *F, double *th, int q, double h)
{
    double vals[13], c, best;
    int k, kb, lo = 6, hi = 6, pass, sp = mft__cal_param_spec(F, q), ch = sp >= 0 ? q : -1;
    double tol = F->mprior > 0 ? 0.25 * F->sigma * F->sigma : 0.0;
    mft__cal_seen seen;
    seen.n = 0;
    for (pass = 0; pass < 6; ++pass) {
        c = th[q];
        best = HUGE_VAL;
        kb = 6;
        for (k = 0; k < 13; ++k) {
            vals[k] = mft__cal_obj_seen(R, F, th, q, c + (k - 6) * h, ch, &seen);
            if (vals[k] < best || (vals[k] == best && abs(k - 6) < abs(kb - 6))) { best = vals[k]; kb = k; }
        }
        /* a plateau: equal to within a quarter of one sample's noise
         * variance (the prior rows tilt it slightly; a snap moved across a
         * sample changes the RSS by far more) */
        lo = hi = kb;
        while (lo > 0 && vals[lo - 1] <= best * (1.0 + 1e-12) + tol) --lo;
        while (hi < 12 && vals[hi + 1] <= best * (1.0 + 1e-12) + tol) ++hi;
        th[q] = c + (0.5 * (lo + hi) - 6) * h;
        if (lo > 0 && hi < 12) break;
    }
    if (sp >= 0) mft__cal_refresh(F, th, q);
    else (void)mft__cal_resid(F, th, -1, R->rb);
    return (lo > 0 && hi < 12 ? 1.0 : -1.0) * (hi - lo + 1) * h;
}

/* the population snap forces become the mean over specimens (the model is
 * unchanged); var (2) receives the variance of that mean: the plateau
 * widths and the spread over specimens */
static void mft__cal_recentre(mft__cal_fit *F, double *th, const double *w2sum, double *var)
{
    int s, k, p;
    for (k = 0; k < 2; ++k) {
        double mean = 0.0, ss = 0.0;
        p = k ? 4 : 1;
        for (s = 0; s < F->nspec; ++s) mean += th[5 + 5 * s + p] / F->nspec;
        for (s = 0; s < F->nspec; ++s) {
            th[5 + 5 * s + p] -= mean;
            ss += th[5 + 5 * s + p] * th[5 + 5 * s + p];
        }
        th[p] += F->dscale[p] * mean;
        var[k] = (w2sum[k] / 12.0 / F->nspec + F->dscale[p] * F->dscale[p] * ss / (F->nspec > 1 ? F->nspec - 1 : 1)) / F->nspec;
    }
}

/* scan the snap forces: the population values, or every specimen's;
 * var (2): their variance (uniform within the plateau of the scan) */
static void mft__cal_scan_snaps(mft__cal_run *R, mft__cal_fit *F, double *th, double h, double var[2], double *svar)
{
    int s, k;
    double w2[2] = {0.0, 0.0}, w;
    if (F->nlaw != 5 || F->control != 0 || !(R->fscan > 0.0)) return;
    if (F->use[MFT_CAL_P_WEIGHT]) /* the ring weight staggers the snaps */
        (void)mft__cal_scan(R, F, th, F->pidx[MFT_CAL_P_WEIGHT], h * MFT__PI * F->R);
    if (F->nd != 5) {
        w = fabs(mft__cal_scan(R, F, th, 1, h));
        var[0] = w * w / 12.0;
        w = fabs(mft__cal_scan(R, F, th, 4, h));
        var[1] = w * w / 12.0;
        return;
    }
    for (s = 0; s < F->nspec; ++s) {
        /* coarse first: the RSS has local plateaus between force levels;
         * svar: the specimen's variance, the prior's where its data leave
         * the value open */
        if (h >= R->fscan) {
            (void)mft__cal_scan(R, F, th, 5 + 5 * s + 1, 8.0 * h / F->dscale[1]);
            (void)mft__cal_scan(R, F, th, 5 + 5 * s + 4, 8.0 * h / F->dscale[4]);
        }
        for (k = 0; k < 2; ++k) {
            int p = k ? 4 : 1;
            w = mft__cal_scan(R, F, th, 5 + 5 * s + p, h / F->dscale[p]) * F->dscale[p];
            w2[k] += w * w;
            if (svar) svar[2 * s + k] = w > 0.0 ? w * w / 12.0 : F->tau * F->tau * F->dscale[p] * F->dscale[p];
        }
    }
    mft__cal_recentre(F, th, w2, var);
}

/* mft_cal_lsq, or just the RSS when nothing is free (MFT baseline) */
static int mft__cal_lsq_or_eval(mft__cal_run *R, mft__cal_fit *F, double *th, const double *step,
                                double *cov, mft_cal_lsq_info *info)
{
    int rc;
    if (F->np > 0) {
        rc = mft_cal_lsq(mft__cal_resid, F, F->np, F->m + F->mprior, th, step, R->max_iter, cov, info, R->ctx);
        if (rc == MFT_ERR_NOMEM) R->nomem = 1;
        return rc;
    }
    memset(info, 0, sizeof *info);
    rc = mft__cal_resid(F, th, -1, R->rb);
    if (rc) return rc;
    info->rss = mft__cal_dot(R->rb, R->rb, F->m);
    info->cond = 1.0;
    return MFT_OK;
}

/* Under force control a snap force is fixed by the training rows only to
 * the plateau between the two training samples it falls between; when a
 * held-out block lies in that gap, the centre of the plateau (where the
 * scan leaves it) misplaces the snap within the block. Every scanned snap
 * force is therefore moved, within the set of values the training
 * rows cannot tell apart (their RSS within a quarter of one sample's noise
 * variance, as in the scan; the shrinkage prior, which is no measurement,
 * left out), to the value that predicts the held-out rows best: the
 * held-out RMS then judges the model, not the tie within the plateau. */
static double mft__cal_obj_data(mft__cal_run *R, mft__cal_fit *F, double *th, int changed)
{
    return mft__cal_resid(F, th, changed, R->rb) == MFT_OK ? mft__cal_dot(R->rb, R->rb, F->m) : HUGE_VAL;
}

static void mft__cal_tiebreak(mft__cal_run *R, mft__cal_fit *F, double *th)
{
    int s, k, ns = F->nd == 5 ? F->nspec : 1, nho;
    double tol = 0.25 * F->sigma * F->sigma, w2[2] = {0.0, 0.0}, var[2];
    mft__cal_select(F, 1);
    nho = F->m;
    mft__cal_select(F, 0);
    if (F->nlaw != 5 || F->control != 0 || !(R->fscan > 0.0) || nho == 0) return;
    for (s = 0; s < ns; ++s)
        for (k = 0; k < 2; ++k) {
            int p = k ? 4 : 1, q = F->nd == 5 ? 5 + 5 * s + p : p, ch = F->nd == 5 ? q : -1, lo = 0, hi = 0, j, jb = 0;
            double h = R->fscan / (F->nd == 5 ? F->dscale[p] : 1.0), c = th[q], base, best = HUGE_VAL;
            base = mft__cal_obj_data(R, F, th, ch);
            while (lo < 40) { th[q] = c - (lo + 1) * h; if (mft__cal_obj_data(R, F, th, ch) > base + tol) break; ++lo; }
            while (hi < 40) { th[q] = c + (hi + 1) * h; if (mft__cal_obj_data(R, F, th, ch) > base + tol) break; ++hi; }
            th[q] = c;
            if (lo + hi == 0) continue;
            mft__cal_select(F, 1);
            best = mft__cal_obj(R, F, th, ch);
            for (j = -lo; j <= hi; ++j) {
                double v;
                if (j == 0) continue;
                th[q] = c + j * h;
                v = mft__cal_obj(R, F, th, ch);
                if (v < best * (1.0 - 1e-9) || (v <= best && abs(j) < abs(jb))) { best = v; jb = j; }
            }
            mft__cal_select(F, 0);
            th[q] = c + jb * h;
            if (ch >= 0) mft__cal_refresh(F, th, q);
            else (void)mft__cal_resid(F, th, -1, R->rb);
        }
    if (F->nd == 5) mft__cal_recentre(F, th, w2, var); /* population = mean specimen again */
}

/* held-out RMS, spread and whiteness of the model th */
static int mft__cal_heldout(mft__cal_run *R, mft__cal_fit *F, const double *th, mft_cal_stage *st, double train_rss)
{
    int rc = MFT_OK;
    mft__cal_select(F, 1);
    if (F->m > 0) {
        rc = mft__cal_resid(F, th, -1, R->r);
        if (!rc && F->delta == 0.0) mft__cal_snap_blind(F, th, R->r, R->J, (size_t)R->rows * R->npmax);
        if (!rc) {
            mft__cal_rms(F, R->r, &st->rms, &st->rms_sd);
            st->white_p = mft__cal_whiteness(F, R->r, R->rho);
        }
    } else {
        mft__cal_select(F, 0);
        st->rms = sqrt(train_rss / (F->m > 0 ? F->m : 1));
        st->rms_sd = 0.0;
        st->white_p = 1.0;
    }
    mft__cal_select(F, 0);
    return rc;
}

/* information criterion with the effective sample size */
static double mft__cal_bic(const mft__cal_run *R, const mft__cal_fit *F, double rss)
{
    double N = F->m > 0 ? F->m : 1, neff = N * R->ratio;
    if (neff < F->np + 2.0) neff = F->np + 2.0;
    return neff * log(rss / N > 1e-300 ? rss / N : 1e-300) + F->np * log(neff);
}

/* fit on the training rows, evaluate on the held-out rows */
static int mft__cal_stage_fit(mft__cal_run *R, mft__cal_fit *F, double *th, mft_cal_stage *st,
                              double *cov, mft_cal_lsq_info *info, double abort_rss)
{
    double step[MFT_CAL_MAX_PARAMS], s2, neff, wid[2] = {0.0, 0.0}, svar[2 * MFT_CAL_MAX_SPEC];
    int rc, i, N, cyc, scans = F->nlaw == 5 && F->control == 0 && !F->use[MFT_CAL_P_DAMPING] && !F->use[MFT_CAL_P_CREEP_K];
    mft__cal_select(F, 0);
    /* robust (pseudo-Huber) fits alternate with the instability-force scans,
     * so that samples on the wrong side of a mis-placed snap do not drag the
     * branch and effect parameters; the last fit is plain least squares */
    F->delta = mft__cal_nscale(R);
    for (cyc = 0; cyc < (scans ? 3 : 1); ++cyc) {
        mft__cal_steps(R, F, th, step);
        rc = mft__cal_lsq_or_eval(R, F, th, step, NULL, info);
        if (rc) { F->delta = 0.0; return rc; }
        mft__cal_scan_snaps(R, F, th, R->fscan, wid, NULL);
        if (cyc == 0 && abort_rss > 0.0 && mft__cal_obj(R, F, th, -1) > abort_rss) {
            /* a candidate that does not reduce the robust training objective
             * of the current model after the first cycle is dropped (it
             * nests the current model, so a useful effect must) */
            F->delta = 0.0;
            return MFT_ERR_NOT_CONVERGED;
        }
    }
    F->delta = 0.0;
    if (scans) {
        mft__cal_scan_snaps(R, F, th, R->fscan, wid, NULL);
        {
            double w2[2];
            mft__cal_scan_snaps(R, F, th, R->fscan / 12.0, w2, svar);
        }
    }
    mft__cal_steps(R, F, th, step);
    rc = mft__cal_lsq_or_eval(R, F, th, step, cov, info);
    if (rc) return rc;
    N = F->m;
    neff = N * R->ratio;
    if (neff < F->np + 2.0) neff = F->np + 2.0;
    if (scans) mft__cal_tiebreak(R, F, th);
    st->rss_train = info->rss;
    st->bic = mft__cal_bic(R, F, info->rss);
    s2 = N > F->np ? info->rss / (N - F->np) : info->rss;
    if (cov) {
        for (i = 0; i < F->np * F->np; ++i) cov[i] *= s2 / R->ratio;
        if (scans) { /* from the scans: each specimen's plateau, and the mean's */
            cov[1 * F->np + 1] = wid[0];
            cov[4 * F->np + 4] = wid[1];
            for (i = 0; F->nd == 5 && i < F->nspec; ++i) {
                int q1 = 5 + 5 * i + 1, q4 = 5 + 5 * i + 4;
                cov[q1 * F->np + q1] = svar[2 * i] / (F->dscale[1] * F->dscale[1]);
                cov[q4 * F->np + q4] = svar[2 * i + 1] / (F->dscale[4] * F->dscale[4]);
            }
        }
    }
    return mft__cal_heldout(R, F, th, st, info->rss);
}

/* signature score of effect e at the current model: the fraction of the
 * training residual explained, to first order, by the effect's signature
 * after projecting out the current model's parameter directions. */
static double mft__cal_score(mft__cal_run *R, mft__cal_fit *cur, const double *thc, int e)
{
    mft__cal_fit G = *cur;
    double thg[MFT_CAL_MAX_PARAMS], step[MFT_CAL_MAX_PARAMS], js[MFT_CAL_MAX_PARAMS], x[MFT_CAL_MAX_PARAMS];
    double rr = 0.0, rs = 0.0, ss = 0.0, cond, *s = R->rt, *r = R->rb, *J = R->J, nomv;
    double cl = 3.0 * (R->noise_ref > 0.0 ? R->noise_ref : 1e-3), init[MFT_CAL_P_COUNT];
    int use[MFT_CAL_P_COUNT], p, i, j, k, np = cur->np, m;
    mft__cal_select(cur, 0);
    m = cur->m;
    if (mft__cal_resid(cur, thc, -1, r)) return 0.0;
    mft__cal_steps(R, cur, thc, step);
    mft__cal_jac(mft__cal_resid, cur, np, m + cur->mprior, thc, step, r, J, R->th_tmp, s);
    for (p = 0; p < MFT_CAL_P_COUNT; ++p) use[p] = cur->use[p];
    p = mft__cal_eff_param[e];
    use[p] = 1;
    if (e == MFT_CAL_CREEP) use[MFT_CAL_P_CREEP_TAU] = 1;
    mft__cal_layout(&G, use);
    /* a small step: the signature of the branches, not of snaps that a
     * large step would move across force levels */
    memcpy(init, R->nom, sizeof init);
    init[p] *= 0.01;
    mft__cal_map(cur, thc, &G, thg, init);
    nomv = init[p];
    mft__cal_select(&G, 0);
    if (mft__cal_resid(&G, thg, -1, s) != MFT_OK) { (void)mft__cal_resid(cur, thc, -1, r); return 0.0; }
    for (i = 0; i < m; ++i) s[i] = (s[i] - r[i]) / nomv;
    (void)mft__cal_resid(cur, thc, -1, r);
    for (i = 0; i < np; ++i) {
        js[i] = 0.0;
        for (k = 0; k < m; ++k) js[i] += J[(size_t)k * np + i] * s[k];
    }
    mft__cal_normal(J, r, m, np, R->jtj, NULL);
    if (np > 0) (void)mft__cal_pinv(R->jtj, np, R->pm, &cond, R->work);
    for (i = 0; i < np; ++i) {
        x[i] = 0.0;
        for (j = 0; j < np; ++j) x[i] += R->pm[i * np + j] * js[j];
    }
    for (k = 0; k < m; ++k) {
        /* residuals clipped at 3 noise SD: samples beside a mis-placed snap
         * would otherwise swamp every smooth signature */
        double sp = s[k], rc = r[k];
        rc = rc > cl ? cl : (rc < -cl ? -cl : rc);
        for (i = 0; i < np; ++i) sp -= J[(size_t)k * np + i] * x[i];
        rr += rc * rc;
        rs += rc * sp;
        ss += sp * sp;
    }
    return (rr > 0.0 && ss > 0.0) ? rs * rs / (rr * ss) : 0.0;
}

/* The drift probe (CALIBRATION.md section 4, "Outside the list: a trend
 * in time"): a term b (t - t0) in the measured channel, t0 the first
 * sample of each trial (a sensor zeroed at the start of every trial), one
 * rate b for all trials; no t column: the sample index. kind 1: the same
 * trend in the controlled input (the load cell under force control), whose
 * column is the model's response to it (a finite difference of the whole
 * simulation at a step of 1e-6 of the input's range per longest trial).
 * Not an effect of the model: a score (Lagrange-multiplier) test at the
 * model, the trend projected orthogonally to the columns of the model's
 * Jacobian (what the law and the effects can absorb of it), on the
 * training and prior rows, the residual clipped at 3 s as for the
 * signatures. The statistic n_eff/N (r.z)^2 / (s^2 z.z) is chi-squared with
 * one degree of freedom under noise of SD s alone; *ss the training sum of
 * squares the trend explains to first order, *share that per training row
 * over s^2, *rate b (to add to the channel, the residual being model -
 * data). */

/* the trend column z of the probe (kind 0: measured channel, 1:
 * controlled input) on the training rows of cur at thc, 0 on its prior
 * rows; r holds cur's residual at thc (restored after kind 1). 0 when
 * there is none. */
static int mft__cal_trend_col(mft__cal_run *R, mft__cal_fit *cur, const double *thc, int kind, double *r, double *z)
{
    const mft_cal_data *d = cur->d;
    const double *t = d->col[MFT_CAL_COL_T];
    int tr, i, k, m = cur->m;
    if (kind == 0) {
        for (tr = 0; tr < d->ntrial; ++tr) {
            int a = d->trial_start[tr];
            if (cur->one_spec > 0 && d->trial_spec[tr] != cur->one_spec - 1) continue;
            for (i = a, k = cur->roff[tr]; i < d->trial_start[tr + 1]; ++i)
                if (cur->rset[i] == cur->which) z[k++] = t ? t[i] - t[a] : (double)(i - a);
        }
    } else { /* the model's response to eps (t - t0) added to its input */
        mft__cal_fit G = *cur;
        double *xp = R->r, xmax = 0.0, tmax = 0.0, eps;
        if (cur->opt && cur->opt->forward) return 0; /* a plug-in model reads the data, not xin */
        for (tr = 0; tr < d->ntrial; ++tr) {
            int a = d->trial_start[tr], b = d->trial_start[tr + 1] - 1;
            double len = t ? t[b] - t[a] : (double)(b - a);
            if (len > tmax) tmax = len;
            for (i = a; i <= b; ++i) if (fabs(cur->xin[i]) > xmax) xmax = fabs(cur->xin[i]);
        }
        if (!(tmax > 0.0) || !(xmax > 0.0)) return 0;
        eps = 1e-6 * xmax / tmax; /* small: the branches' response, not snaps moved across samples */
        for (tr = 0; tr < d->ntrial; ++tr) {
            int a = d->trial_start[tr];
            for (i = a; i < d->trial_start[tr + 1]; ++i) xp[i] = cur->xin[i] + eps * (t ? t[i] - t[a] : (double)(i - a));
        }
        G.xin = xp;
        G.memo = NULL;
        k = mft__cal_resid(&G, thc, -1, z) == MFT_OK;
        if (mft__cal_resid(cur, thc, -1, r) != MFT_OK || !k) return 0;
        for (k = 0; k < m; ++k) z[k] = (z[k] - r[k]) / eps;
    }
    for (k = m; k < m + cur->mprior; ++k) z[k] = 0.0;
    return 1;
}

/* the score test of column z against the residual r (mm rows) and the
 * Jacobian J (np columns, R->pm its pseudo-inverse normal matrix):
 * returns the statistic, *ss, *share, *rate as mft__cal_trends says */
static double mft__cal_trend_test(const mft__cal_run *R, const double *J, int np, int m, int mm, const double *r,
                                  const double *z, double s, double neff, double *ss, double *share, double *rate)
{
    double js[MFT_CAL_MAX_PARAMS], x[MFT_CAL_MAX_PARAMS], rz = 0.0, zz = 0.0, cl = 3.0 * s;
    int i, j, k;
    *ss = *share = *rate = 0.0;
    for (i = 0; i < np; ++i) {
        js[i] = 0.0;
        for (k = 0; k < mm; ++k) js[i] += J[(size_t)k * np + i] * z[k];
    }
    for (i = 0; i < np; ++i) {
        x[i] = 0.0;
        for (j = 0; j < np; ++j) x[i] += R->pm[i * np + j] * js[j];
    }
    for (k = 0; k < mm; ++k) {
        double zp = z[k], rc = r[k] > cl ? cl : (r[k] < -cl ? -cl : r[k]);
        for (i = 0; i < np; ++i) zp -= J[(size_t)k * np + i] * x[i];
        rz += rc * zp;
        zz += zp * zp;
    }
    if (!(zz > 0.0)) return 0.0;
    *ss = rz * rz / zz;
    *share = *ss / (m * s * s);
    *rate = -rz / zz;
    return neff * *ss / (s * s);
}

/* training sum of squares of the model th with every residual clipped at
 * 3 s (the scale of mft__cal_trend's sums: samples beside a misplaced
 * snap count as 3 s, not as their millimetres) */
static double mft__cal_clipped_rss(mft__cal_run *R, mft__cal_fit *F, const double *th, double s)
{
    double sum = 0.0, c2 = 9.0 * s * s;
    int k;
    mft__cal_select(F, 0);
    if (mft__cal_resid(F, th, -1, R->rb)) return HUGE_VAL;
    for (k = 0; k < F->m; ++k) sum += R->rb[k] * R->rb[k] < c2 ? R->rb[k] * R->rb[k] : c2;
    return sum;
}

/* a trend that matters: significant at the candidates' level (0.999 for
 * the pair of probes, 0.9995 each: 12.116) under the AR(1) noise of the
 * floor (the statistic carries n_eff / N); with `material` also
 * explaining at least 1.1^2 - 1 = 0.21 noise variances per row, the margin
 * by which the loop calls a model at the noise (rms <= 1.1 x floor): in
 * the rounds' competition, and in the verdict when the floor is the
 * white-noise value of smooth misfit (no noise model to test against) */
static int mft__cal_trend_matters(double stat, double share, int material)
{
    return stat > 12.116 && (!material || share > 0.21);
}

/* both probes (measured channel, controlled input) at the model th, one
 * Jacobian for the two, tested with n_eff / N = neff (material: see
 * mft__cal_trend_matters): the one that matters with the larger statistic
 * (else the measured channel's); returns its statistic, *kind which */
static double mft__cal_trends(mft__cal_run *R, mft__cal_fit *F, const double *th, double s, double neff, int material,
                              int *kind, double *ss, double *share, double *rate)
{
    double step[MFT_CAL_MAX_PARAMS], cond, st0 = 0.0, st1 = 0.0, ss1 = 0.0, sh1 = 0.0, r1 = 0.0;
    double *r = R->rb, *z = R->rt, *J = R->J;
    int np = F->np, m, mm;
    *kind = 0;
    *ss = *share = *rate = 0.0;
    if (!(s > 0.0)) return 0.0;
    mft__cal_select(F, 0);
    m = F->m;
    mm = m + F->mprior;
    if (m < 2 || mft__cal_resid(F, th, -1, r)) return 0.0;
    mft__cal_steps(R, F, th, step);
    mft__cal_jac(mft__cal_resid, F, np, mm, th, step, r, J, R->th_tmp, z);
    if (mft__cal_resid(F, th, -1, r)) return 0.0;
    mft__cal_normal(J, r, mm, np, R->jtj, NULL);
    if (np > 0) (void)mft__cal_pinv(R->jtj, np, R->pm, &cond, R->work);
    if (mft__cal_trend_col(R, F, th, 0, r, z)) st0 = mft__cal_trend_test(R, J, np, m, mm, r, z, s, neff, ss, share, rate);
    if (mft__cal_trend_col(R, F, th, 1, r, z)) st1 = mft__cal_trend_test(R, J, np, m, mm, r, z, s, neff, &ss1, &sh1, &r1);
    if (mft__cal_trend_matters(st1, sh1, material) && (!mft__cal_trend_matters(st0, *share, material) || st1 > st0)) {
        *kind = 1;
        *ss = ss1;
        *share = sh1;
        *rate = r1;
        return st1;
    }
    return st0;
}

/* per-specimen laws k1, k2, k3, l1, l2 of theta: their median (and SD
 * over specimens, sd may be NULL); the number of specimens, 0 if one law
 * is not trilinear */
static int mft__cal_spec_values(const mft__cal_fit *F, const double *th, double med[5], double *sd)
{
    double v[5][MFT_CAL_MAX_SPEC];
    int s, k;
    for (s = 0; s < F->nspec; ++s) {
        mft_cft_model m;
        if (mft__cal_model(F, th, s, &m) != MFT_OK || m.law.nseg != 3) return 0;
        v[0][s] = m.law.k[0]; v[1][s] = m.law.k[1]; v[2][s] = m.law.k[2];
        v[3][s] = m.law.brk[0]; v[4][s] = m.law.brk[1];
    }
    for (k = 0; k < 5; ++k) {
        double mean = 0.0, ss = 0.0;
        for (s = 0; s < F->nspec; ++s) mean += v[k][s] / F->nspec;
        for (s = 0; s < F->nspec; ++s) ss += (v[k][s] - mean) * (v[k][s] - mean);
        if (sd) sd[k] = F->nspec > 1 ? sqrt(ss / (F->nspec - 1)) : 0.0;
        med[k] = mft__cal_median(v[k], F->nspec);
    }
    return F->nspec;
}

/* move specimen s's value of law parameter p by dv and no other
 * specimen's (s = -1, or one specimen: the population value). The last
 * specimen's deviation is minus the sum of the others' unless p is
 * scanned, so the population takes dv / nspec and the others' deviations
 * give it back. */
static void mft__cal_shift_spec(const mft__cal_fit *F, double *th, int s, int p, double dv)
{
    int k, last = F->nspec - 1;
    if (s < 0 || F->nd != F->nlaw || F->nspec < 2) { th[p] += dv; return; }
    if (mft__cal_scanned(F, p)) { th[F->nlaw + s * F->nd + p] += dv / F->dscale[p]; return; }
    th[p] += dv / F->nspec;
    for (k = 0; k < last; ++k) th[F->nlaw + k * F->nd + p] -= dv / (F->nspec * F->dscale[p]);
    if (s < last) th[F->nlaw + s * F->nd + p] += dv / F->dscale[p];
}

/* RSS of the plain residual over every data row (training and held out) */
static double mft__cal_rss_all(mft__cal_run *R, mft__cal_fit *F, double *th)
{
    double v = 0.0, dl = F->delta;
    int w;
    F->delta = 0.0;
    for (w = 0; w < 2; ++w) {
        mft__cal_select(F, w);
        if (F->m > 0) v += mft__cal_obj_data(R, F, th, -1);
    }
    mft__cal_select(F, 0);
    F->delta = dl;
    return v;
}

/* A snap force that a specimen's trials only bound (they end before its
 * instability, or never reach it) is no measurement, whatever curvature
 * of the residual the fit finds at it (a model that reaches its peak on
 * a trial's last samples has a residual that is linear in the peak force
 * from below and flat from above). Test: moved out of the trials' reach
 * (f1 up, f2 down, by a fifth of f1 - f2, halved while that law is not
 * valid), the model's residual over every row grows by less than 9 noise
 * variances (3 SD on the effective sample size); then bnd[s][0] (f1) or
 * bnd[s][1] (f2) is 1. The model at th is left as it was. */
static void mft__cal_snap_bounds(mft__cal_run *R, mft__cal_fit *F, double *th, double s2, int (*bnd)[2])
{
    double base, tl[5], t2[MFT_CAL_MAX_PARAMS];
    int s, k, h, ns = F->nd == 5 ? F->nspec : 1;
    memset(bnd, 0, sizeof(int) * 2 * MFT_CAL_MAX_SPEC);
    if (F->nlaw != 5 || (F->opt && F->opt->forward) || !(s2 > 0.0)) return;
    base = mft__cal_rss_all(R, F, th);
    for (s = 0; s < ns; ++s) {
        mft__cal_law_values(F, th, F->nd == 5 ? s : -1, tl);
        for (k = 0; k < 2; ++k) {
            double dv = (k ? -0.2 : 0.2) * (tl[1] - tl[4]), v = HUGE_VAL;
            for (h = 0; h < 4 && !(v < HUGE_VAL); ++h, dv *= 0.5) {
                memcpy(t2, th, sizeof(double) * (size_t)F->np);
                mft__cal_shift_spec(F, t2, F->nd == 5 ? s : -1, k ? 4 : 1, dv);
                v = mft__cal_rss_all(R, F, t2);
            }
            bnd[s][k] = v < HUGE_VAL && v - base < 9.0 * s2 / (R->ratio > 0.0 ? R->ratio : 1.0);
        }
    }
    (void)mft__cal_rss_all(R, F, th);
}

/* Per-specimen laws: median and SD over specimens of k1, k2, k3, l1, l2,
 * and the SD of each median from the fit covariance cov (np x np): the
 * gradient of the median with respect to theta by central differences,
 * then g^T cov g. Under force control the population snap forces are the
 * mean of the specimens' (their covariance entries hold the variance of
 * that mean), so only the specimens' entries enter. */
static void mft__cal_spec_summary(mft_cal_report *rep, const mft__cal_fit *F, const double *th, const double *cov,
                                  const int (*bnd)[2])
{
    double tp[MFT_CAL_MAX_PARAMS], g[5][MFT_CAL_MAX_PARAMS], hi[5], lo[5];
    int k, q, j, s, np = F->np;
    rep->spec_n = 0;
    if (F->nlaw != 5 || F->nd != 5) return;
    if (!mft__cal_spec_values(F, th, rep->spec_p, rep->spec_sd)) return;
    rep->spec_n = F->nspec;
    memcpy(tp, th, sizeof(double) * (size_t)np);
    for (q = 0; q < np; ++q) {
        double h = 1e-6 * (fabs(th[q]) > 1e-3 ? fabs(th[q]) : 1e-3);
        int ok;
        tp[q] = th[q] + h;
        ok = mft__cal_spec_values(F, tp, hi, NULL);
        tp[q] = th[q] - h;
        ok = ok && mft__cal_spec_values(F, tp, lo, NULL);
        tp[q] = th[q];
        for (k = 0; k < 5; ++k) g[k][q] = ok ? (hi[k] - lo[k]) / (2.0 * h) : 0.0;
    }
    if (mft__cal_scanned(F, 1)) for (k = 0; k < 5; ++k) g[k][1] = g[k][4] = 0.0;
    for (k = 0; k < 5; ++k) {
        double v = 0.0;
        for (q = 0; q < np; ++q)
            for (j = 0; j < np; ++j)
                if (g[k][q] != 0.0 && g[k][j] != 0.0) v += g[k][q] * cov[(size_t)q * np + j] * g[k][j];
        rep->spec_se[k] = sqrt(fabs(v)); /* infinite: it depends on a parameter the data do not fix */
    }
    /* a median that moves with a snap force the data only bound is not
     * identified either (with one bounded specimen of three, when that
     * specimen is the median one) */
    for (s = 0; s < F->nspec; ++s)
        for (j = 0; j < 2; ++j) {
            double tl[5];
            if (!bnd[s][j]) continue;
            mft__cal_law_values(F, th, s, tl);
            memcpy(tp, th, sizeof(double) * (size_t)np);
            mft__cal_shift_spec(F, tp, s, j ? 4 : 1, (j ? -1e-3 : 1e-3) * (tl[1] - tl[4]));
            if (!mft__cal_spec_values(F, tp, hi, NULL)) continue;
            for (k = 0; k < 5; ++k)
                if (hi[k] != rep->spec_p[k]) rep->spec_se[k] = HUGE_VAL;
        }
}

/* SD and state of theta[q] for the report (step: the steps of the final
 * fit, 0 where it held a parameter; bnd: mft__cal_snap_bounds). The last
 * specimen's deviation, minus the sum of the others', gets the SD of that
 * sum; a snap force the data only bound (a specimen's, or the population's
 * when any specimen's is) is a one-sided bound; a parameter the fit held
 * and no scan measured is not identified. */
static void mft__cal_param_sd(mft_cal_report *rep, int n, const mft__cal_fit *F, int q, const double *step,
                              const double *cov, const int (*bnd)[2])
{
    int np = F->np, sp = mft__cal_param_spec(F, q), p = sp >= 0 ? (q - F->nlaw) % F->nd : q;
    int a, b, s, k = F->nlaw == 5 && q < F->nlaw + mft__cal_nblock(F) ? (p == 1 ? 0 : p == 4 ? 1 : -1) : -1, any = 0;
    double v = cov[(size_t)q * np + q];
    rep->pstate[n] = MFT_CAL_SD_OK;
    if (sp >= 0 && sp == F->nspec - 1 && !mft__cal_scanned(F, p)) { /* implied */
        v = 0.0;
        for (a = 0; a < sp; ++a)
            for (b = 0; b < sp; ++b) v += cov[(size_t)(F->nlaw + F->nd * a + p) * np + F->nlaw + F->nd * b + p];
    } else if (step[q] == 0.0 && v == 0.0) rep->pstate[n] = MFT_CAL_SD_HELD;
    if (!(v < HUGE_VAL)) rep->pstate[n] = MFT_CAL_SD_UNFIXED;
    if (k >= 0) {
        for (s = 0; s < (F->nd == 5 ? F->nspec : 1); ++s) any |= bnd[s][k];
        if (sp >= 0 ? bnd[sp][k] : any) rep->pstate[n] = k ? MFT_CAL_SD_UPPER : MFT_CAL_SD_LOWER;
    }
    rep->psd[n] = rep->pstate[n] == MFT_CAL_SD_OK ? sqrt(fabs(v)) : NAN;
}

static void mft__cal_fill_params(mft_cal_report *rep, const mft_cal_data *d, const mft__cal_fit *F,
                                 const double *th, const double *cov, const double *step, const int (*bnd)[2])
{
    static const char *const lawn[5] = {"k1", "f1", "k3", "w_open", "f2"};
    int i, p, n = 0;
    for (i = 0; i < F->nlaw; ++i) {
        snprintf(rep->pname[n], sizeof rep->pname[0], "%s", lawn[i]);
        rep->pval[n] = th[i];
        mft__cal_param_sd(rep, n, F, i, step, cov, bnd);
        ++n;
    }
    for (i = 0; i < mft__cal_nblock(F); ++i) {
        int q = F->nlaw + i;
        if (F->nlaw)
            snprintf(rep->pname[n], sizeof rep->pname[0], "dev_%s_spec_%d", lawn[i % F->nd], d->spec_id[i / F->nd]);
        else
            snprintf(rep->pname[n], sizeof rep->pname[0], "eta_specimen_%d", d->spec_id[i]);
        rep->pval[n] = mft__cal_dev(F, th, i / F->nd, i % F->nd); /* the last specimen's: implied */
        mft__cal_param_sd(rep, n, F, q, step, cov, bnd);
        ++n;
    }
    for (p = 0; p < MFT_CAL_P_COUNT; ++p)
        if (F->use[p]) {
            int q = F->pidx[p];
            snprintf(rep->pname[n], sizeof rep->pname[0], "%s", mft__cal_pnames[p]);
            rep->pval[n] = th[q];
            mft__cal_param_sd(rep, n, F, q, step, cov, bnd);
            ++n;
        }
    rep->np = n;
    {
        mft_cft_model m;
        if (mft__cal_model(F, th, -1, &m) == MFT_OK) rep->law = m.law;
        else (void)mft__cal_law_from(th, F->nlaw, &rep->law);
    }
    for (p = 0; p < MFT_CAL_P_COUNT; ++p) rep->effect[p] = F->use[p] ? th[F->pidx[p]] : 0.0;
    if (F->use[MFT_CAL_P_CREEP_TAU]) rep->effect[MFT_CAL_P_CREEP_TAU] = exp(th[F->pidx[MFT_CAL_P_CREEP_TAU]]);
    mft__cal_spec_summary(rep, F, th, cov, bnd);
}

static void mft__cal_setup(const mft_cal_data *d, mft__cal_fit *F, int nlaw, int *rset, int *roff,
                           double *pred, double *tmp, const mft_cal_opts *opt)
{
    memset(F, 0, sizeof *F);
    F->d = d;
    F->opt = opt;
    F->nlaw = nlaw;
    F->folds = d->folds;
    F->R = d->R;
    F->control = d->control == 1;
    F->xin = d->col[F->control ? MFT_CAL_COL_U : MFT_CAL_COL_F];
    F->ymeas = d->col[F->control ? MFT_CAL_COL_F : MFT_CAL_COL_U];
    F->rset = rset;
    if (opt && opt->mft_circ.nseg > 0) F->fixed = opt->mft_circ;
    else mft_law_table_s1_circ(&F->fixed);
    F->roff = roff;
    F->pred = pred;
    F->tmp = tmp;
    F->gsign = d->gravity == MFT_CAL_GRAVITY_FREE_END_DOWN ? 1.0
             : (d->gravity == MFT_CAL_GRAVITY_FREE_END_UP ? -1.0 : 0.0);
    mft__cal_split(d, rset);
    F->nspec = d->nspec;
    F->nd = d->nspec >= 2 ? (nlaw > 0 ? nlaw : 1) : 0;
    F->tau = 0.1;
    F->sigma = 1.0;
    for (nlaw = 0; nlaw < 5; ++nlaw) F->dscale[nlaw] = 1.0;
}

/* the dev scales: each law value's magnitude (f2, near zero, on f1's) */
static void mft__cal_dscales(mft__cal_fit *F, const double *th)
{
    int p;
    for (p = 0; p < F->nlaw; ++p) F->dscale[p] = fabs(th[p]) > 1e-6 ? fabs(th[p]) : 1e-6;
    if (F->nlaw == 5) F->dscale[4] = F->dscale[1];
}


static int mft__cal_check(const mft_cal_data *d, const mft_cal_opts *opt, char *msg, size_t cap)
{
    static const char *const cn[MFT_CAL_COL_COUNT] = {"trial", "specimen", "t", "F", "u", "ur", "theta"};
    int c, i;
    if (!d || d->n < 1 || d->ntrial < 1) { snprintf(msg, cap, "no data"); return MFT_ERR_ARG; }
    if (d->control != 0 && d->control != 1) {
        snprintf(msg, cap, "control %d is neither force (0) nor displacement (1)", d->control);
        return MFT_ERR_ARG;
    }
    if (!d->col[MFT_CAL_COL_F] || !d->col[MFT_CAL_COL_U]) { snprintf(msg, cap, "the data need both an F and a u column"); return MFT_ERR_ARG; }
    for (c = MFT_CAL_COL_T; c <= MFT_CAL_COL_U; ++c)
        if (d->col[c])
            for (i = 0; i < d->n; ++i)
                if (!mft__finite(d->col[c][i]) || fabs(d->col[c][i]) > 1e12) {
                    snprintf(msg, cap, "%s = %g in data row %d is not a usable number (finite, |value| <= 1e12)", cn[c],
                             d->col[c][i], i + 1);
                    return MFT_ERR_NONFINITE;
                }
    if (d->structure == 1 && !opt->forward) {
        if (d->modules < 1 || d->modules > MFT_MAX_MODULES || !(d->R > 0.0) || !mft__finite(d->R)) {
            snprintf(msg, cap, "an MFT file must declare '# modules: N' (1..%d) and '# R: radius'", MFT_MAX_MODULES);
            return MFT_ERR_ARG;
        }
    } else if (d->folds < 1 || d->folds > MFT_CAL_MAX_FOLDS || !(d->R > 0.0) || !(d->R < 1e6)) {
        int nf = d->folds < 1 || d->folds > MFT_CAL_MAX_FOLDS, nr = !(d->R > 0.0) || !(d->R < 1e6);
        snprintf(msg, cap, "CFT data need %s%s%s: a 'Folds: 3' or 'R: 2 mm' line, or the setup option",
                 nf ? "the number of folds (1..64)" : "", nf && nr ? " and " : "", nr ? "R (0 < R < 1e6 mm)" : "");
        return MFT_ERR_ARG;
    }
    if (d->nspec > MFT_CAL_MAX_SPEC) {
        snprintf(msg, cap, "%d specimens, at most %d", d->nspec, MFT_CAL_MAX_SPEC);
        return MFT_ERR_CAPACITY;
    }
    return MFT_OK;
}

/* one block for everything the run needs */
static double *mft__cal_alloc(mft__cal_run *R, const mft_cal_data *d, void *ctx, double **pred, double **tmp,
                              double **raw, int **rset, int **roff)
{
    int tr, maxlen = 0, np = 5 + 5 * d->nspec + MFT_CAL_P_COUNT, rows = d->n + 5 * d->nspec;
    size_t need, q = (size_t)np * np, base, nkey = 2 * (size_t)MFT__CAL_MEMO * d->ntrial;
    size_t kd = (sizeof(mft_cft_model) + sizeof(double) - 1) / sizeof(double); /* a key in doubles */
    double *mem;
    if (np > MFT_CAL_MAX_PARAMS) np = MFT_CAL_MAX_PARAMS;
    for (tr = 0; tr < d->ntrial; ++tr)
        if (d->trial_start[tr + 1] - d->trial_start[tr] > maxlen) maxlen = d->trial_start[tr + 1] - d->trial_start[tr];
    need = 3 * (size_t)rows + MFT_CAL_MAX_PARAMS + (size_t)rows * np + 2 * (size_t)d->n + (size_t)maxlen +
           2 * (size_t)d->n + 3 * (size_t)d->ntrial + 9 * q + 2 * (size_t)np +
           (size_t)MFT_CAL_EFFECT_COUNT * (q + MFT_CAL_MAX_PARAMS) + (size_t)d->n + (size_t)d->ntrial + 16;
    base = need; /* the memo: y, keys, the val, next and rw flags, then rp, rr and rd */
    need += (size_t)MFT__CAL_MEMO * d->n + nkey * kd + (nkey + 3 * (size_t)d->ntrial) / 2 + 1 + 2 * (size_t)d->n +
            (size_t)d->ntrial;
    mem = (double *)MFT_MALLOC(sizeof(double) * need, ctx);
    if (!mem) return NULL;
    R->memo.n = d->n;
    R->memo.ntrial = d->ntrial;
    R->memo.y = mem + base;
    R->memo.key = (mft_cft_model *)(void *)(R->memo.y + (size_t)MFT__CAL_MEMO * d->n);
    R->memo.val = (int *)(void *)(R->memo.y + (size_t)MFT__CAL_MEMO * d->n + nkey * kd);
    R->memo.next = R->memo.val + nkey;
    memset(R->memo.val, 0, sizeof(int) * (nkey + 2 * (size_t)d->ntrial));
    R->memo.rw = R->memo.next + 2 * d->ntrial;
    for (tr = 0; tr < d->ntrial; ++tr) R->memo.rw[tr] = -1;
    R->memo.rp = R->memo.y + (size_t)MFT__CAL_MEMO * d->n + nkey * kd + (nkey + 3 * (size_t)d->ntrial) / 2 + 1;
    R->memo.rr = R->memo.rp + d->n;
    R->memo.rd = R->memo.rr + d->n;
    R->npmax = np;
    R->rows = rows;
    R->r = mem;
    R->rb = R->r + rows;
    R->rt = R->rb + rows;
    R->th_tmp = R->rt + rows;
    R->J = R->th_tmp + MFT_CAL_MAX_PARAMS;
    *pred = R->J + (size_t)rows * np;
    *tmp = *pred + d->n;
    *raw = *tmp + maxlen;                    /* 2n + 3 ntrial (MFT model cache) */
    R->jtj = *raw + 2 * (size_t)d->n + 3 * (size_t)d->ntrial;
    R->pm = R->jtj + q;
    R->cov = R->pm + q;
    R->work = R->cov + q;                    /* 2 q + 2 np */
    R->ccov = R->work + 2 * q + 2 * (size_t)np;
    R->cth = R->ccov + (size_t)MFT_CAL_EFFECT_COUNT * q;
    R->rcov = R->cth + (size_t)MFT_CAL_EFFECT_COUNT * MFT_CAL_MAX_PARAMS;
    *rset = (int *)(R->rcov + q);
    *roff = *rset + d->n;
    return mem;
}

/* start values: the S10 recipe (force control), the first sawtooth
 * (displacement control), or nothing (MFT: the laws are given) */
static int mft__cal_start(mft__cal_run *R, const mft_cal_data *d, const mft_cal_opts *opt, mft_cal_report *rep,
                          int mftb, double *th, int *nlaw)
{
    int rc, i, k, kind[3] = {0, 0, 0};
    double c[3][5];
    for (i = 0; i < MFT_CAL_MAX_PARAMS; ++i) th[i] = 0.0;
    R->nstart = 0;
    if (mftb) { *nlaw = 0; return MFT_OK; }
    if (d->control == 0) {
        rc = mft__cal_s10(d, opt, rep, R->ctx);
        if (rc == MFT_ERR_NOMEM) R->nomem = 1;
        if (rc == MFT_OK && rep->s10_ok) {
            kind[0] = rep->s10_trilinear ? 5 : 1;
            c[0][0] = rep->s10_p[0];
            if (kind[0] == 5) {
                c[0][1] = rep->s10_f1;
                c[0][2] = rep->s10_p[2];
                c[0][3] = rep->s10_p[4] - rep->s10_f2 / rep->s10_p[2];
                c[0][4] = rep->s10_f2;
            }
        }
    } else kind[0] = mft__cal_start_disp(d, R->J, c[0]);
    kind[1] = mft__cal_start_cloud(d, c[1]);
    *nlaw = kind[0] == 5 || kind[1] == 5 ? 5 : (kind[0] || kind[1] ? 1 : 0);
    if (*nlaw == 0) *nlaw = kind[1] = mft__cal_start_open(d, c[1]); /* the open branch alone */
    if (*nlaw == 0) {
        snprintf(rep->msg, sizeof rep->msg,
                 "no start for the fit: no sample with F > 0 and u > 0 on the closed branch, and no open branch to "
                 "read one from (%s)",
                 d->control ? "no crosshead travel under tension" : "the S10 recipe found no extension branch either");
        return MFT_ERR_LAW;
    }
    if (*nlaw == 5 && kind[1] == 5 && kind[0] == 1) { /* S10 saw no snap: its k1 with the cloud's branches */
        kind[2] = 5;
        for (k = 0; k < 5; ++k) c[2][k] = c[1][k];
        c[2][0] = c[0][0];
        c[2][1] = c[1][1] * c[0][0] / c[1][0];
    }
    for (i = 0; i < 3; ++i)
        if (kind[i] == *nlaw && R->nstart < 3) {
            for (k = 0; k < 5; ++k) R->start[R->nstart][k] = c[i][k];
            R->nstart++;
        }
    for (k = 0; k < 5; ++k) th[k] = R->start[0][k];
    return MFT_OK;
}

/* A start for the sensor offset: the displacement at F = 0 on the closed
 * branch. A trial that starts at rest (|F| < 2 % of the force range) gives
 * its first u; one that starts under tension (a crosshead zero off the
 * tube's rest: displacement control) the intercept of the line u(F)
 * through its first samples (until F has moved by 5 % of the range, at
 * most 20 samples). Trials starting under compression (open, or pushed
 * into contact) give nothing; nor does a trial that starts open near F =
 * 0, hence the smallest value over trials, 0 if none; work: ntrial
 * doubles. */
static double mft__cal_offset_start(const mft_cal_data *d, double Fr, double *work)
{
    const double *F = d->col[MFT_CAL_COL_F], *u = d->col[MFT_CAL_COL_U];
    int tr, i, nd = 0;
    for (tr = 0; tr < d->ntrial; ++tr) {
        int a = d->trial_start[tr], b = d->trial_start[tr + 1];
        double sf = 0, su = 0, sff = 0, sfu = 0, m = 0, det;
        if (fabs(F[a]) < 0.02 * Fr) { work[nd++] = u[a]; continue; }
        if (F[a] < 0.0) continue;
        for (i = a; i < b && i < a + 20 && fabs(F[i] - F[a]) < 0.05 * Fr; ++i) {
            sf += F[i]; su += u[i]; sff += F[i] * F[i]; sfu += F[i] * u[i]; m += 1.0;
        }
        det = m * sff - sf * sf;
        if (m < 4.0 || !(det > 1e-12 * Fr * Fr * m * m)) continue;
        if (!((m * sfu - sf * su) / det > 0.0)) continue;
        work[nd++] = (su - (m * sfu - sf * su) / det * sf) / m;
    }
    return nd > 0 ? mft__cal_select_k(work, nd, 0) : 0.0;
}

/* the start law of the data with u shifted by -d0 (the displacement
 * control recipe, else the data cloud): 5 if found, 0 otherwise
 * (MFT_ERR_NOMEM sets R->nomem) */
static int mft__cal_start_shifted(mft__cal_run *R, const mft_cal_data *d, double d0, double th[5])
{
    mft_cal_data dd = *d;
    double *buf = (double *)MFT_MALLOC(sizeof(double) * ((size_t)d->n + 5 * (size_t)d->ntrial + 1), R->ctx);
    int i, kind = 0;
    if (!buf) { R->nomem = 1; return 0; }
    for (i = 0; i < d->n; ++i) buf[i] = d->col[MFT_CAL_COL_U][i] - d0;
    dd.col[MFT_CAL_COL_U] = buf;
    if (d->control == 1) kind = mft__cal_start_disp(&dd, buf + d->n, th);
    if (kind != 5) kind = mft__cal_start_cloud(&dd, th);
    MFT_FREE(buf, R->ctx);
    return kind == 5 ? 5 : 0;
}

/* data scales for start values and difference steps of the effects */
static void mft__cal_scales(mft__cal_run *R, const mft_cal_data *d, const double *th)
{
    const double *F = d->col[MFT_CAL_COL_F], *u = d->col[MFT_CAL_COL_U];
    double fmin = HUGE_VAL, fmax = -HUGE_VAL, umin = HUGE_VAL, umax = -HUGE_VAL, Fr, ur, S, k1;
    int tr, i, nd = 0, p, nf = d->folds > 0 ? d->folds : 1;
    for (i = 0; i < d->n; ++i) {
        if (F[i] < fmin) fmin = F[i];
        if (F[i] > fmax) fmax = F[i];
        if (u[i] < umin) umin = u[i];
        if (u[i] > umax) umax = u[i];
    }
    Fr = fmax - fmin > 1e-9 ? fmax - fmin : 1.0;
    ur = umax - umin > 1e-9 ? umax - umin : 1.0;
    R->dtm = 1.0;
    if (d->col[MFT_CAL_COL_T]) {
        for (tr = 0; tr < d->ntrial; ++tr)
            for (i = d->trial_start[tr] + 1; i < d->trial_start[tr + 1]; ++i)
                R->rb[nd++] = d->col[MFT_CAL_COL_T][i] - d->col[MFT_CAL_COL_T][i - 1];
        if (nd > 0) R->dtm = mft__cal_select_k(R->rb, nd, nd / 2);
    }
    for (R->ntau = 1, tr = 0; d->col[MFT_CAL_COL_T] && tr < d->ntrial; ++tr) {
        double T = d->col[MFT_CAL_COL_T][d->trial_start[tr + 1] - 1] - d->col[MFT_CAL_COL_T][d->trial_start[tr]];
        while (R->ntau < 7 && R->dtm * (double)(1 << R->ntau) <= T) R->ntau++;
    }
    nd = 0;
    for (tr = 0; tr < d->ntrial; ++tr)
        for (i = d->trial_start[tr] + 1; i < d->trial_start[tr + 1]; ++i) {
            double df = fabs(F[i] - F[i - 1]);
            if (df > 1e-12) R->rb[nd++] = df;
        }
    R->fscan = nd > 0 ? mft__cal_select_k(R->rb, nd, nd / 2) / (3.0 * 2.0 * MFT__PI * d->R) : 0.0;
    k1 = th[0] > 0.0 ? th[0] : 1.0;
    S = 2.0 * MFT__PI * d->R * k1;
    R->nom[MFT_CAL_P_DAMPING] = 0.5 * S * R->dtm;
    R->nom[MFT_CAL_P_FRICTION] = 0.01 * Fr;
    R->nom[MFT_CAL_P_WEIGHT] = 0.01 * Fr / nf;
    R->nom[MFT_CAL_P_REST_OFFSET] = 0.01 * ur / nf;
    R->nom[MFT_CAL_P_COMPLIANCE] = 0.01 * ur / Fr;
    R->nom[MFT_CAL_P_CREEP_K] = 0.2 * k1;
    R->nom[MFT_CAL_P_CREEP_TAU] = log(5.0 * R->dtm);
    R->nom[MFT_CAL_P_SENSOR_OFFSET] = 0.01 * ur;
    for (p = 0; p < MFT_CAL_P_COUNT; ++p) R->step_nom[p] = fabs(R->nom[p]);
    R->d0_data = mft__cal_offset_start(d, Fr, R->rb);
}

/* noise floor and its lag-1 correlation from the training residual of th
 * (full: the reported floor; mft__cal_noise says which); 1 when the
 * correlation is at the top of the lag-1/2 bracket (smooth misfit) */
static int mft__cal_noise_of(mft__cal_run *R, const double *th, int full, double *sd, double *rho)
{
    mft__cal_fit *F = &R->F;
    double dl = F->delta;
    int top = 0;
    F->delta = 0.0;
    mft__cal_select(F, 0);
    *sd = *rho = 0.0;
    if (mft__cal_resid(F, th, -1, R->r) == MFT_OK) top = mft__cal_noise(F, R->r, R->J, full, sd, rho);
    F->delta = dl;
    return top;
}

/* theta t of fit f (compliance in it) moved to series compliance C with
 * every branch kept: each specimen's k1 and k3 stiffen so that n/(Lc k)
 * + C is unchanged (f1, f2 and the open stable phase do not move), the
 * population the mean specimen again. 0 if a branch would be left with
 * less than 10 % of its compliance for the folds. */
static int mft__cal_comply_set(const mft__cal_fit *f, double *t, double C)
{
    double tl[MFT_CAL_MAX_SPEC][5], Lc = 2.0 * MFT__PI * f->R, c0 = t[f->pidx[MFT_CAL_P_COMPLIANCE]];
    int s, k, ns = f->nd == f->nlaw && f->nspec > 1 ? f->nspec : 1, p;
    if (f->nlaw < 1 || f->folds < 1) return 0;
    for (s = 0; s < ns; ++s) {
        mft__cal_law_values(f, t, ns > 1 ? s : -1, tl[s]);
        for (k = 0; k < (f->nlaw == 5 ? 2 : 1); ++k) {
            double *kv = &tl[s][2 * k], cf = 1.0 / *kv + (c0 - C) * Lc / f->folds;
            if (!(*kv > 0.0) || !(cf > 0.1 / *kv)) return 0;
            *kv = 1.0 / cf;
        }
    }
    for (k = 0; k < (f->nlaw == 5 ? 2 : 1); ++k) {
        double mean = 0.0;
        p = 2 * k;
        for (s = 0; s < ns; ++s) mean += tl[s][p] / ns;
        t[p] = mean;
        for (s = 0; s + 1 < ns; ++s) t[f->nlaw + s * f->nd + p] = (tl[s][p] - mean) / f->dscale[p];
    }
    t[f->pidx[MFT_CAL_P_COMPLIANCE]] = C;
    return 1;
}

/* theta t of fit f given every specimen's law values tl (5 each): the
 * population the mean specimen, the deviations from it */
static void mft__cal_put_laws(const mft__cal_fit *f, double *t, double tl[][5])
{
    int s, k, ns = f->nspec;
    for (k = 0; k < 5; ++k) {
        double mean = 0.0;
        for (s = 0; s < ns; ++s) mean += tl[s][k] / ns;
        t[k] = mean;
        for (s = 0; s + 1 < ns; ++s) t[5 + 5 * s + k] = (tl[s][k] - mean) / f->dscale[k];
        t[5 + 5 * (ns - 1) + k] = 0.0; /* implied */
    }
}

/* Specimen s's branches read off its training rows. On a sample where no
 * fold is on the spinodal or in contact, the folds' travel X = x - C F -
 * d0 - n w0 = (F/Lc) (n_c/k1 + n_o/k3) + n_o ws is linear in (1/k1, 1/k3,
 * ws): least squares with the counts n_c, n_o of closed and open folds
 * from the model th first, then twice with each sample's count the one
 * its travel is nearest to on the branches read. The spinodal keeps its
 * slope k2 (under displacement control it decides whether a fold snaps
 * or is held) and the snap forces leave the range of the forces each
 * branch was read at. The fit alone cannot move k3 or ws across the point
 * where the contraction trials' open folds would close; this start is on
 * the far side. 1 if tl was read. */
static int mft__cal_branch_fold_counts(const mft__cal_fit *cf, const mft_cft_model *m, const double *w, int *no)
{
    int j, nc = 0, nf = cf->folds;
    *no = 0;
    for (j = 0; j < nf; ++j) {
        int ph = w[j] > 0.0 ? mft_law_phase(&m->law, w[j] - m->effect[MFT_CAL_P_REST_OFFSET]) : 1;
        if (ph == 0) ++nc; else if (ph == 2) ++*no;
    }
    return nc + *no == nf;
}

static int mft__cal_branch_read(const mft__cal_fit *cf, const double *th, int s, double *wbuf, size_t wcap, double *ybuf,
                                double noise, int iter, const double *kf, int nkf, double tl[][5])
{
    const mft_cal_data *d = cf->d;
    double p[3] = {0, 0, 0}, Lc = 2.0 * MFT__PI * cf->R, C, d0, w0, fo = HUGE_VAL, fc = -HUGE_VAL;
    int tr, i, j, k, nf = cf->folds, pass;
    mft_cft_model m;
    if (cf->use[MFT_CAL_P_WEIGHT] || mft__cal_model(cf, th, s, &m) != MFT_OK || m.law.nseg != 3) return 0;
    C = m.effect[MFT_CAL_P_COMPLIANCE];
    d0 = m.effect[MFT_CAL_P_SENSOR_OFFSET];
    w0 = m.effect[MFT_CAL_P_REST_OFFSET];
    for (pass = 0; pass < 4; ++pass) {
        double M[9] = {0}, b[3] = {0}, Mi[9], wk[40], cond;
        if (pass > 0 && pass < 3 && !iter) continue;
        int nrow = 0, nopen = 0;
        for (tr = 0; tr < d->ntrial; ++tr) {
            int a = d->trial_start[tr], n = d->trial_start[tr + 1] - a;
            if (d->trial_spec[tr] != s) continue;
            if (pass == 0 && ((size_t)n * nf > wcap || mft__cal_sim_trial(cf, th, tr, ybuf, wbuf) != MFT_OK)) continue;
            for (i = 0; i < n; ++i) {
                double Fi = cf->ymeas[a + i], X = cf->xin[a + i] - C * Fi - d0 - nf * w0, f = Fi / Lc, row[3], eb = HUGE_VAL;
                int no = 0;
                if (cf->rset[a + i] != 0) continue;
                if (pass == 0) {
                    if (!mft__cal_branch_fold_counts(cf, &m, wbuf + (size_t)i * nf, &no)) continue;
                } else
                    for (k = 0; k <= nf; ++k) {
                        double e = fabs(X - f * ((nf - k) * p[0] + k * p[1]) - k * p[2]);
                        if (e < eb) { eb = e; no = k; }
                    }
                if (pass == 3) {
                    if (no > 0 && f < fo) fo = f;
                    if (no < nf && f > fc) fc = f;
                    continue;
                }
                row[0] = f * (nf - no); row[1] = f * no; row[2] = no;
                for (j = 0; j < 3; ++j) {
                    b[j] += row[j] * X;
                    for (k = 0; k < 3; ++k) M[3 * j + k] += row[j] * row[k];
                }
                ++nrow;
                nopen += no > 0;
            }
        }
        if (pass == 3) break;
        if (nrow < 4 || nopen < 2 || mft__cal_pinv(M, 3, Mi, &cond, wk) < 3) return 0;
        for (j = 0; j < 3; ++j) p[j] = Mi[3 * j] * b[0] + Mi[3 * j + 1] * b[1] + Mi[3 * j + 2] * b[2];
        if (!(p[0] > 0.0 && p[1] > 0.0 && p[2] > 0.0)) return 0;
    }
    for (k = 0; k < nkf; ++k) { /* the spinodal slope k2 kf[k] times the model's */
        double k2 = kf[k] * m.law.k[1], den;
        mft__cal_law_values(cf, th, s, tl[k]);
        tl[k][0] = 1.0 / p[0];
        tl[k][2] = 1.0 / p[1];
        tl[k][3] = p[2];
        if (tl[k][1] < fc + noise / Lc) tl[k][1] = fc + noise / Lc;
        den = 1.0 / tl[k][2] - 1.0 / k2;
        if (k2 < 0.0 && den > 0.0) tl[k][4] = (tl[k][1] / tl[k][0] - tl[k][1] / k2 - tl[k][3]) / den;
        if (tl[k][4] > fo - noise / Lc) tl[k][4] = fo - noise / Lc;
    }
    return 1;
}

/* law values tl (k1, f1, k3, ws, f2) with the spinodal slope k2 times
 * fac, the branches and f1 kept (f2 follows); 0 if that law is not valid */
static int mft__cal_k2_scaled(double tl[5], double fac)
{
    double l1 = tl[1] / tl[0], l2 = tl[3] + tl[4] / tl[2], k2, den;
    if (!(l2 > l1) || !(tl[0] > 0.0) || !(tl[2] > 0.0)) return 0;
    k2 = fac * (tl[4] - tl[1]) / (l2 - l1);
    den = 1.0 / tl[2] - 1.0 / k2;
    if (!(k2 < 0.0) || !(den > 0.0)) return 0;
    tl[4] = (l1 - tl[1] / k2 - tl[3]) / den;
    return tl[3] + tl[4] / tl[2] > l1;
}

/* robust training objective of specimen s's rows alone (no prior rows) */
static double mft__cal_spec_obj(mft__cal_run *R, const mft__cal_fit *cf, const double *t, int s)
{
    mft__cal_fit G = *cf;
    double v;
    G.one_spec = s + 1;
    mft__cal_select(&G, 0);
    G.mprior = 0;
    v = G.m > 0 ? mft__cal_robj(R, &G, t) : HUGE_VAL;
    return v;
}

/* every specimen's law replaced by the best (its own rows' robust
 * objective; a specimen's rows depend on its law and the effects only) of
 * its law and its branches read off the data (mft__cal_branch_read: in
 * the model's phases, then iterated on the samples' nearest counts; and
 * both again in the phases of the other specimens' mean law, for a law
 * that puts the folds in no readable phase) */
static void mft__cal_branches(mft__cal_run *R, const mft__cal_fit *cf, double *t)
{
    static const double kf[3] = {1.0, 0.88, 1.12};
    double tl[MFT_CAL_MAX_SPEC][5], tc[3][5], tn[MFT_CAL_MAX_PARAMS], mean[5], best;
    int s, k, v, o, sw, ns = cf->nspec;
    size_t cap = (size_t)R->rows * R->npmax;
    if (cf->nlaw != 5 || cf->nd != 5 || ns < 2 || cf->control != 1) return;
    for (s = 0; s < ns; ++s) mft__cal_law_values(cf, t, s, tl[s]);
    for (sw = 0; sw < 2 * ns; ++sw) { /* twice: the others' mean read too */
        s = sw % ns;
        mft__cal_put_laws(cf, tn, tl);
        for (k = 5 * (ns + 1); k < cf->np; ++k) tn[k] = t[k];
        best = mft__cal_spec_obj(R, cf, tn, s);
        for (v = 0; v < 4; ++v) {
            double tm[MFT_CAL_MAX_SPEC][5], val;
            memcpy(tm, tl, sizeof tm);
            if (v >= 2) {
                for (k = 0; k < 5; ++k) {
                    mean[k] = 0.0;
                    for (o = 0; o < ns; ++o) if (o != s) mean[k] += tl[o][k] / (ns - 1);
                    tm[s][k] = mean[k];
                }
            }
            mft__cal_put_laws(cf, tn, tm);
            for (k = 5 * (ns + 1); k < cf->np; ++k) tn[k] = t[k];
            if (!mft__cal_branch_read(cf, tn, s, R->J, cap, R->rt, R->noise_ref, v & 1, kf, 3, tc)) continue;
            for (o = 0; o < 3; ++o) {
                memcpy(tm[s], tc[o], sizeof tc[o]);
                mft__cal_put_laws(cf, tn, tm);
                val = mft__cal_spec_obj(R, cf, tn, s);
                if (val < best) { best = val; memcpy(tl[s], tc[o], sizeof tc[o]); }
            }
        }
    }
    mft__cal_put_laws(cf, tn, tl);
    for (k = 5 * (ns + 1); k < cf->np; ++k) tn[k] = t[k];
    memcpy(t, tn, sizeof(double) * (size_t)cf->np);
}

/* Each specimen's law refitted alone on its own trials, the effects held
 * (its 5 law values by LM, no prior, from the best nlm of four starts by
 * their objective: its own law in t, the population's, k2 x 1.12 and x
 * 0.88; the best training fit kept), then the population the
 * mean specimen again. Under displacement control the joint fit moves a
 * specimen's law only together with the implied last one and against
 * the prior, and a law that puts a contraction trial's open folds past
 * the closing snap is a wall it does not cross; alone, a specimen has 5
 * parameters and none of that. Returns the robust training objective of
 * the result (HUGE_VAL if a specimen failed: t is then unchanged). */
static double mft__cal_spec_refit(mft__cal_run *R, mft__cal_fit *cf, double *t, int nlm)
{
    double tl[MFT_CAL_MAX_SPEC][5], g[MFT_CAL_MAX_PARAMS], gb[MFT_CAL_MAX_PARAMS], step[MFT_CAL_MAX_PARAMS], v;
    int s, k, p, st, ns = cf->nspec, np = cf->np;
    mft__cal_fit G;
    mft_cal_lsq_info inf;
    if (cf->nlaw != 5 || cf->nd != 5 || ns < 2 || cf->control != 1) return HUGE_VAL;
    G = *cf;
    G.nd = 0;
    mft__cal_layout(&G, cf->use);
    for (s = 0; s < ns; ++s) {
        double best = HUGE_VAL;
        G.one_spec = s + 1;
        mft__cal_select(&G, 0);
        if (G.m == 0) { mft__cal_law_values(cf, t, s, tl[s]); continue; }
        double sv[4], sg[4][MFT_CAL_MAX_PARAMS];
        int ord[4] = {0, 1, 2, 3}, i, j;
        for (st = 0; st < 4; ++st) { /* the starts, screened by their objective */
            sv[st] = HUGE_VAL;
            mft__cal_law_values(cf, t, st == 1 ? -1 : s, sg[st]);
            if (st >= 2 && !mft__cal_k2_scaled(sg[st], st == 2 ? 1.12 : 0.88)) continue;
            for (p = 0; p < MFT_CAL_P_COUNT; ++p) if (G.use[p]) sg[st][G.pidx[p]] = t[cf->pidx[p]];
            sv[st] = mft__cal_robj(R, &G, sg[st]);
        }
        for (i = 1; i < 4; ++i)
            for (j = i; j > 0 && sv[ord[j]] < sv[ord[j - 1]]; --j) { k = ord[j]; ord[j] = ord[j - 1]; ord[j - 1] = k; }
        /* the three fits at the Huber scale of the noise floor (their
         * robust RSS compared) */
        G.delta = mft__cal_nscale(R);
        for (i = 0; i < nlm && sv[ord[i]] < HUGE_VAL; ++i) { /* LM from the best nlm */
            memcpy(g, sg[ord[i]], sizeof(double) * (size_t)G.np);
            mft__cal_steps(R, &G, g, step);
            for (k = 5; k < G.np; ++k) step[k] = 0.0; /* the effects are the model's */
            if (mft_cal_lsq(mft__cal_resid, &G, G.np, G.m, g, step, R->max_iter, NULL, &inf, R->ctx) != MFT_OK) continue;
            if (inf.rss < best) { best = inf.rss; memcpy(gb, g, sizeof(double) * 5); }
        }
        if (!(best < HUGE_VAL)) return HUGE_VAL;
        memcpy(tl[s], gb, sizeof(double) * 5);
    }
    mft__cal_put_laws(cf, g, tl);
    for (k = 5 + 5 * ns; k < np; ++k) g[k] = t[k];
    mft__cal_select(cf, 0);
    v = mft__cal_robj(R, cf, g);
    if (v < HUGE_VAL) memcpy(t, g, sizeof(double) * (size_t)np);
    return v;
}

/* C of the refitted t (its objective best) refined about it: the snaps
 * fix it finer than the scan's grid; returns the objective reached */
static double mft__cal_comply_fine(mft__cal_run *R, mft__cal_fit *cf, double *t, double best)
{
    static const double fine[4] = {0.86, 1.16, 0.93, 1.08};
    double tt[MFT_CAL_MAX_PARAMS];
    int k;
    for (k = 0; k < 4 && best < HUGE_VAL; ++k) {
        double v, C = t[cf->pidx[MFT_CAL_P_COMPLIANCE]];
        memcpy(tt, t, sizeof(double) * (size_t)cf->np);
        if (!mft__cal_comply_set(cf, tt, fine[k] * C)) continue;
        mft__cal_branches(R, cf, tt);
        v = mft__cal_spec_refit(R, cf, tt, 3);
        if (v < best) { best = v; memcpy(t, tt, sizeof(double) * (size_t)cf->np); }
    }
    return best;
}

/* One search (CALIBRATION.md section 4), used by the baseline, by every
 * candidate, by the current model's refit from a candidate and by the
 * last polish: each start polished the same way (mft__cal_search_start:
 * the stage fit, then under displacement control with several specimens
 * its optimum refitted specimen by specimen and fitted again), then every
 * specimen of the winner given its best law over the optima met
 * (mft__cal_search_mix) and fitted once more; the answer the lowest
 * training objective of all (an incumbent, when given, is a start already
 * polished), so that it hangs neither on one start, nor on which stage
 * came first, nor on a specimen's local optimum. */
#define MFT__CAL_NOPT 16
typedef struct mft__cal_search {
    mft__cal_fit *F;
    double abort_rss;          /* a start dropped after its first cycle above
                                  this robust objective (0: never)          */
    int nfit, ok, lastrc;      /* starts fitted; a winner; the last failure */
    double rmin, rmax;         /* held-out RMS over the fitted starts       */
    double th[MFT_CAL_MAX_PARAMS];
    mft_cal_stage st;          /* the winner (rss_train HUGE_VAL: none yet) */
    int nopt;                  /* optima kept for mft__cal_search_mix (the
                                  first MFT__CAL_NOPT met)                  */
    double opt[MFT__CAL_NOPT][MFT_CAL_MAX_PARAMS];
    mft_cal_lsq_info info;
    double *cov, *scratch;     /* np x np: the winner's covariance, a fit's */
} mft__cal_search;

static void mft__cal_search_init(mft__cal_search *S, mft__cal_fit *F, double *cov, double *scratch, double abort_rss)
{
    memset(S, 0, sizeof *S);
    S->F = F;
    S->cov = cov;
    S->scratch = scratch;
    S->abort_rss = abort_rss;
    S->rmin = HUGE_VAL;
    S->st.rss_train = HUGE_VAL;
    S->lastrc = MFT_ERR_NOT_CONVERGED;
}

/* start t fitted (t moves to its optimum); 1 if it is the new winner */
static int mft__cal_search_fit(mft__cal_run *R, mft__cal_search *S, double *t)
{
    mft__cal_fit *F = S->F;
    mft_cal_stage st;
    mft_cal_lsq_info inf;
    memset(&st, 0, sizeof st);
    S->lastrc = mft__cal_stage_fit(R, F, t, &st, S->scratch, &inf, S->abort_rss);
    if (S->lastrc) return 0;
    S->nfit++;
    if (st.rms < S->rmin) S->rmin = st.rms;
    if (st.rms > S->rmax) S->rmax = st.rms;
    if (S->nopt < MFT__CAL_NOPT) memcpy(S->opt[S->nopt++], t, sizeof(double) * (size_t)F->np);
    if (!(st.rss_train < S->st.rss_train)) return 0;
    S->st = st;
    S->info = inf;
    S->ok = 1;
    memcpy(S->th, t, sizeof(double) * (size_t)F->np);
    memcpy(S->cov, S->scratch, sizeof(double) * (size_t)F->np * F->np);
    return 1;
}

/* the search's specimen-wise steps apply: displacement control, several
 * specimens, the five-value law per specimen */
static int mft__cal_search_specwise(const mft__cal_fit *F)
{
    return F->nlaw == 5 && F->nd == 5 && F->nspec > 1 && F->control == 1;
}

/* an optimum t of the search refitted specimen by specimen (every
 * specimen's branches read off its own training rows, mft__cal_branches,
 * its law refitted alone, mft__cal_spec_refit, with a compliance at C
 * nearby too, mft__cal_comply_fine) and fitted again; under displacement
 * control with several specimens. 1 if it won. */
static int mft__cal_search_respec(mft__cal_run *R, mft__cal_search *S, const double *t)
{
    mft__cal_fit *F = S->F;
    double t2[MFT_CAL_MAX_PARAMS], v;
    if (!mft__cal_search_specwise(F)) return 0;
    memcpy(t2, t, sizeof(double) * (size_t)F->np);
    mft__cal_branches(R, F, t2);
    v = mft__cal_spec_refit(R, F, t2, 1);
    if (!(v < HUGE_VAL)) return 0;
    if (F->use[MFT_CAL_P_COMPLIANCE]) (void)mft__cal_comply_fine(R, F, t2, v);
    return mft__cal_search_fit(R, S, t2);
}

/* one start polished: fitted, then its optimum refitted specimen by
 * specimen (mft__cal_search_respec). 1 if the start won. */
static int mft__cal_search_start(mft__cal_run *R, mft__cal_search *S, double *t)
{
    int won = mft__cal_search_fit(R, S, t);
    if (S->lastrc) return won;
    return mft__cal_search_respec(R, S, t) || won;
}

/* the search's end: a specimen's rows depend on its law and the effects
 * only, so each specimen of the winner takes the best (its own rows'
 * robust objective) of its laws in every optimum the search met (moved to
 * the winner's compliance with its branches kept, mft__cal_comply_set),
 * and the result is fitted as one more start; under displacement control
 * with several specimens. 1 if it won. */
static int mft__cal_search_mix(mft__cal_run *R, mft__cal_search *S)
{
    mft__cal_fit *F = S->F;
    double tl[MFT_CAL_MAX_SPEC][5], tm[MFT_CAL_MAX_SPEC][5], best[MFT_CAL_MAX_SPEC], t[MFT_CAL_MAX_PARAMS],
        o[MFT_CAL_MAX_PARAMS];
    int s, k, j, ch = 0, ns = F->nspec, np = F->np, qc = F->use[MFT_CAL_P_COMPLIANCE] ? F->pidx[MFT_CAL_P_COMPLIANCE] : -1;
    if (!S->ok || S->nopt < 2 || !mft__cal_search_specwise(F)) return 0;
    memcpy(t, S->th, sizeof(double) * (size_t)np);
    for (s = 0; s < ns; ++s) {
        mft__cal_law_values(F, t, s, tl[s]);
        best[s] = mft__cal_spec_obj(R, F, t, s);
    }
    for (k = 0; k < S->nopt; ++k) {
        memcpy(o, S->opt[k], sizeof(double) * (size_t)np);
        if (qc >= 0 && !mft__cal_comply_set(F, o, t[qc])) continue;
        for (s = 0; s < ns; ++s) {
            double v;
            memcpy(tm, tl, sizeof tm);
            mft__cal_law_values(F, o, s, tm[s]);
            mft__cal_put_laws(F, t, tm);
            v = mft__cal_spec_obj(R, F, t, s);
            if (v < best[s]) { best[s] = v; memcpy(tl[s], tm[s], sizeof tm[s]); ch = 1; }
        }
    }
    if (!ch) return 0;
    mft__cal_put_laws(F, t, tl);
    for (j = 5 * (ns + 1); j < np; ++j) t[j] = S->th[j];
    return mft__cal_search_fit(R, S, t);
}

/* start t moved by a few percent (p = 1, 2: snap forces +-4 %, branch
 * stiffnesses -+3 %; p = 0: as it is) */
static void mft__cal_perturb(const mft__cal_fit *F, double *t, int p)
{
    static const double fac[3][3] = {{1.0, 1.0, 1.0}, {1.04, 0.96, 1.03}, {0.96, 1.04, 0.97}};
    if (F->nlaw != 5) return;
    t[4] += (fac[p][1] - 1.0) * fabs(t[1]);
    t[1] *= fac[p][0];
    t[0] *= fac[p][2];
    t[2] *= fac[p][2];
}

/* baseline: the search (mft__cal_search) from every start law as read and
 * each perturbed (mft__cal_perturb); the spread of the held-out RMS over
 * the fitted starts is reported */
static int mft__cal_baseline(mft__cal_run *R, mft_cal_report *rep, double *th, mft_cal_lsq_info *info)
{
    mft__cal_fit *F = &R->F;
    double tb[MFT_CAL_MAX_PARAMS], t0[MFT_CAL_MAX_PARAMS];
    int use0[MFT_CAL_P_COUNT], p, s, ns = F->nlaw == 5 ? 3 : 1;
    mft__cal_search S;
    mft_cal_stage bst;
    for (p = 0; p < MFT_CAL_P_COUNT; ++p) use0[p] = 0;
    mft__cal_layout(F, use0);
    memcpy(t0, th, sizeof t0);
    mft__cal_search_init(&S, F, R->cov, R->ccov, 0.0);
    if (R->nstart > 1) ns = 3 * R->nstart;
    for (s = 0; s < ns; ++s) {
        int c = R->nstart > 1 ? s % R->nstart : 0, sp = R->nstart > 1 ? s / R->nstart : s;
        memcpy(tb, t0, sizeof tb);
        for (p = 0; p < F->nlaw && R->nstart > 0; ++p) tb[p] = R->start[c][p];
        mft__cal_perturb(F, tb, sp);
        (void)mft__cal_search_start(R, &S, tb);
    }
    (void)mft__cal_search_mix(R, &S);
    rep->nstart = S.nfit;
    if (!S.ok) {
        snprintf(rep->msg, sizeof rep->msg, "baseline fit failed from every start: %s", mft_result_string(S.lastrc));
        return S.lastrc ? S.lastrc : MFT_ERR_NOT_CONVERGED;
    }
    memcpy(th, S.th, sizeof(double) * (size_t)F->np);
    *info = S.info;
    bst = S.st;
    rep->start_spread = S.rmin > 0.0 ? (S.rmax - S.rmin) / S.rmin : 0.0;
    bst.effect = -1;
    bst.z = 0.0;
    rep->stage[0] = bst;
    rep->nstage = 1;
    rep->rms_before = bst.rms;
    rep->rms_before_sd = bst.rms_sd;
    rep->np_before_ = F->np;
    memcpy(rep->theta_before_, th, sizeof(double) * (size_t)F->np);
    rep->rank = info->rank;
    rep->cond = info->cond;
    return MFT_OK;
}

/* 1-D profile of the compliance candidate: C from 5 % to 90 % of the
 * closed-branch fold compliance n/(Lc k1) of t, every branch kept
 * (mft__cal_comply_set); t moves to the C of the lowest robust training
 * objective (the robust scale of the residual, mft__cal_robj: no scale
 * fixed beforehand, so C values whose misfits differ in kind compare on
 * one footing). The branches alone cannot tell C from softer folds:
 * the profile is decided by the snaps (the sawtooth of displacement
 * control, the jump sizes of force control), where C and k2 interact.
 * Under displacement control with several specimens, every specimen's
 * branches are read off its data and its law refitted alone at every C
 * of the grid (a profile over C, not a ranking of unfitted models).
 * alt, *altv: the best C of another basin so far (HUGE_VAL: none),
 * replaced when this profile finds a better one (alt may be NULL). */
static void mft__cal_comply_scan(mft__cal_run *R, mft__cal_fit *cf, double *t, double *alt, double *altv)
{
    static const double frac[9] = {0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.75, 0.9};
    double top[3][MFT_CAL_MAX_PARAMS], tv[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, tt[MFT_CAL_MAX_PARAMS], c1;
    int k, j, ia = -1, np = cf->np, prof = cf->control == 1 && cf->nd == 5, ntop = prof ? 3 : 1;
    if (!(t[0] > 0.0)) return;
    c1 = cf->folds / (2.0 * MFT__PI * cf->R * t[0]);
    t[cf->pidx[MFT_CAL_P_COMPLIANCE]] = 0.0; /* the branches of the model without it */
    mft__cal_select(cf, 0);
    for (k = 0; k < 9; ++k) {
        double v = HUGE_VAL;
        memcpy(tt, t, sizeof(double) * (size_t)np);
        if (!mft__cal_comply_set(cf, tt, frac[k] * c1)) continue;
        mft__cal_branches(R, cf, tt);
        if (prof) v = mft__cal_spec_refit(R, cf, tt, 3);
        mft__cal_select(cf, 0);
        if (!(v < HUGE_VAL)) v = mft__cal_robj(R, cf, tt);
        for (j = ntop - 1; j >= 0 && v < tv[j]; --j) {
            if (j + 1 < ntop) { tv[j + 1] = tv[j]; memcpy(top[j + 1], top[j], sizeof(double) * (size_t)np); }
            tv[j] = v;
            memcpy(top[j], tt, sizeof(double) * (size_t)np);
        }
    }
    if (!(tv[0] < HUGE_VAL)) return;
    memcpy(t, top[0], sizeof(double) * (size_t)np);
    if (!prof) return;
    /* the best C of another basin (at least 1.5 times apart): a local
     * optimum of the profile the caller fits too, so that the
     * least-squares fit of the candidate decides between the two */
    for (j = 1; j < ntop && alt; ++j) {
        double ca = top[j][cf->pidx[MFT_CAL_P_COMPLIANCE]], cb = top[0][cf->pidx[MFT_CAL_P_COMPLIANCE]];
        if (!(tv[j] < *altv) || !(ca > 1.5 * cb || cb > 1.5 * ca)) continue;
        *altv = tv[j];
        memcpy(alt, top[j], sizeof(double) * (size_t)np);
        ia = j;
        break;
    }
    mft__cal_comply_fine(R, cf, t, tv[0]);
    if (ia >= 0) *altv = mft__cal_comply_fine(R, cf, alt, *altv); /* a new one */
}

/* candidate e refitted from the current model (several starts where the
 * effect moves the snaps or enters through a time constant); 1 if it fitted */
static int mft__cal_try(mft__cal_run *R, const double *th, int e, double rob_cur, mft__cal_fit *cf,
                        mft_cal_stage *cst, double *cth, double *ccov, mft_cal_lsq_info *cinfo)
{
    mft__cal_fit *F = &R->F;
    int use[MFT_CAL_P_COUNT], pe = mft__cal_eff_param[e], p, s, starts, fresh;
    double tstart[MFT_CAL_MAX_PARAMS], alt[MFT_CAL_MAX_PARAMS], altv = HUGE_VAL;
    mft__cal_search S;
    for (p = 0; p < MFT_CAL_P_COUNT; ++p) use[p] = F->use[p];
    use[pe] = 1;
    if (e == MFT_CAL_CREEP) use[MFT_CAL_P_CREEP_TAU] = 1;
    *cf = *F;
    mft__cal_layout(cf, use);
    starts = e == MFT_CAL_CREEP ? 1 + R->ntau : e == MFT_CAL_REST_OFFSET ? 2 : ((e == MFT_CAL_GRAVITY || e == MFT_CAL_FRICTION) ? 3 : 1);
    if (e == MFT_CAL_SENSOR_OFFSET && R->d0_data != 0.0) starts = 2;
    if (e == MFT_CAL_COMPLIANCE && F->nlaw > 0 && !F->use[MFT_CAL_P_COMPLIANCE]) starts = 4;
    /* under displacement control the fit has many local optima (a snap a
     * sample early or late): one more start from the law read off the data */
    fresh = F->control == 1 && F->nlaw == 5 && R->nstart > 0 && e != MFT_CAL_COMPLIANCE ? starts++ : -1;
    mft__cal_search_init(&S, cf, ccov, R->pm, 0.999 * rob_cur);
    for (s = 0; s < starts; ++s) {
        double init[MFT_CAL_P_COUNT];
        memcpy(init, R->nom, sizeof init);
        if (e == MFT_CAL_CREEP) init[MFT_CAL_P_CREEP_TAU] = log((s == 0 ? 3.0 : (double)(1 << (s - 1))) * R->dtm);
        if (e == MFT_CAL_GRAVITY || e == MFT_CAL_FRICTION || e == MFT_CAL_REST_OFFSET) init[pe] *= s == 0 ? 1.0 : (s == 1 ? 4.0 : 16.0);
        if (e == MFT_CAL_SENSOR_OFFSET && s == 1) init[pe] = R->d0_data; /* the offset the data show at rest */
        mft__cal_map(F, th, cf, tstart, init);
        /* creep: from the current model at tau = 3 dtm, then from its
         * population law with every specimen at it, tau = dtm, 2 dtm, ...
         * up to the longest trial (R->ntau octaves). A model without creep
         * has bent each specimen's law to its own trials' loading in time;
         * those deviations hold the fit in a local optimum, and the fit
         * in tau alone has basins about an octave wide */
        if (e == MFT_CAL_CREEP && s >= 1 && s <= R->ntau)
            for (p = cf->nlaw; p < cf->nlaw + mft__cal_nblock(cf); ++p) tstart[p] = 0.0; /* specimens at the population */
        if (s == fresh) {
            memcpy(tstart, R->start[0], sizeof(double) * 5);
            for (p = 5; p < 5 + mft__cal_nblock(cf); ++p) tstart[p] = 0.0;
        }
        if (e == MFT_CAL_SENSOR_OFFSET && s == 1 && cf->nlaw == 5) {
            /* and the law read off the data corrected by it: an offset
             * puts the baseline on the wrong branches */
            double tl[5];
            if (mft__cal_start_shifted(R, F->d, R->d0_data, tl) == 5) {
                memcpy(tstart, tl, sizeof tl);
                for (p = 5; p < 5 + mft__cal_nblock(cf); ++p) tstart[p] = 0.0; /* specimens at the population */
            }
        }
        if (e == MFT_CAL_COMPLIANCE && s == 3 && starts == 4) { /* the scans' best other basin */
            if (!(altv < HUGE_VAL)) continue;
            memcpy(tstart, alt, sizeof(double) * (size_t)cf->np);
        } else if (e == MFT_CAL_COMPLIANCE && s > 0 && starts == 4) {
            /* a model without it has put the series spring into the folds
             * (n/(Lc k) + C is all the data see on a branch): from the
             * current model (s = 1) or the start law read off the data
             * (s = 2), the best C of a scan that hands part of the fold
             * compliance to the spring */
            if (s == 2 && cf->nlaw == 5 && R->nstart > 0) {
                memcpy(tstart, R->start[0], sizeof(double) * 5);
                for (p = 5; p < 5 + mft__cal_nblock(cf); ++p) tstart[p] = 0.0;
            }
            mft__cal_comply_scan(R, cf, tstart, alt, &altv);
        }
        (void)mft__cal_search_start(R, &S, tstart);
        /* a start that reached the noise leaves the others nothing to find;
         * not so for a compliance: on the training rows at the noise, a
         * snap inside a held-out block can still sit samples off (the
         * training rows do not fix it), so its starts are all fitted and
         * the best training fit kept */
        if (S.ok && S.st.rss_train <= 1.1025 * R->noise_ref * R->noise_ref * cf->m && e != MFT_CAL_COMPLIANCE) break;
    }
    (void)mft__cal_search_mix(R, &S);
    if (!S.ok) return 0;
    {
        int q = cf->pidx[pe];
        *cinfo = S.info;
        *cst = S.st;
        cst->effect = e;
        cst->z = ccov[q * cf->np + q] > 0.0 ? fabs(S.th[q]) / sqrt(ccov[q * cf->np + q]) : 0.0;
        memcpy(cth, S.th, sizeof(double) * (size_t)cf->np);
    }
    return 1;
}

/* chi-squared quantiles at 0.999 for 1..3 degrees of freedom */
static const double mft__cal_chi2_999[3] = {10.828, 13.816, 16.266};

/* Is candidate c (np_c parameters) a significant improvement on the model
 * cur (np_cur) it nests? The likelihood-ratio statistic of the training
 * rows, n_eff/N (RSS_cur - RSS_c) / s^2 with s^2 = RSS_c / (N - np_c)
 * the noise floor of the candidate's own residual (misfit it leaves counts
 * as noise, so structure is not taken for signal), against the 0.999
 * chi-squared quantile of the added parameters; and the held-out RMS
 * must not rise (a fit that only bends to the training rows). */
static int mft__cal_accept(const mft__cal_run *R, const mft_cal_stage *c, int np_c, const mft_cal_stage *cur, int np_cur,
                           int N)
{
    int df = np_c - np_cur;
    double s2 = N > np_c ? c->rss_train / (N - np_c) : 0.0, lr;
    if (df < 1 || !(s2 > 0.0)) return 0;
    lr = R->ratio * (cur->rss_train - c->rss_train) / s2;
    return lr > mft__cal_chi2_999[df < 3 ? df - 1 : 2] && c->rms <= cur->rms;
}

/* the compliance fit f (parameters th, covariance cov, held-out RMS rms
 * against cur without it) recorded: its C counts as not separable from
 * k1, k3 when the two are one direction of the fit (|corr| > 0.95) and
 * the C that direction allows (|C| + 1 SD; only the SD when fitted is
 * set, for a C the loop kept) is at least 5 % of the closed-branch fold
 * compliance n/(Lc k1). A linear law (no snap) is left out: its one
 * stiffness is the slope of folds and machine together, and the report
 * already says the law is linear as far as the data go. */
static void mft__cal_comply_record(mft__cal_run *R, const mft__cal_fit *f, const double *th, const double *cov, double rms,
                                   double cur, int fitted)
{
    int q = f->pidx[MFT_CAL_P_COMPLIANCE];
    double c = mft__cal_comply_corr(f, cov), Lc = 2.0 * MFT__PI * f->R, sdC = sqrt(cov[q * f->np + q]);
    double allow = (fitted ? 0.0 : fabs(th[q])) + sdC;
    R->comply_rms = rms;
    R->comply_cur = cur;
    R->comply_C = th[q];
    R->comply_corr = f->nlaw == 5 && th[0] > 0.0 && allow * Lc * th[0] / f->folds > 0.05 ? c : 0.0;
}

/* when the loop stopped before trying a compliance (the baseline already
 * at the noise): its candidate fitted once, only to record whether the
 * data could tell it from the law; the model is not changed */
static void mft__cal_comply_probe(mft__cal_run *R, const mft_cal_report *rep, double *th)
{
    mft__cal_fit *F = &R->F, cf;
    mft_cal_stage cs;
    mft_cal_lsq_info ci;
    double *cth = R->cth + (size_t)MFT_CAL_COMPLIANCE * MFT_CAL_MAX_PARAMS;
    double *ccov = R->ccov + (size_t)MFT_CAL_COMPLIANCE * R->npmax * R->npmax;
    if (!rep->applicable[MFT_CAL_COMPLIANCE] || F->use[MFT_CAL_P_COMPLIANCE] || R->comply_rms >= 0.0 || F->nlaw < 1 ||
        (F->opt && F->opt->forward))
        return;
    /* no early drop (abort objective 0): a C the data cannot tell from the
     * law leaves the objective flat, and that is what is to be recorded */
    if (mft__cal_try(R, th, MFT_CAL_COMPLIANCE, 0.0, &cf, &cs, cth, ccov, &ci))
        mft__cal_comply_record(R, &cf, cth, ccov, cs.rms, rep->stage[rep->nstage - 1].rms, 0);
    mft__cal_select(F, 0);
}

/* the current model refitted by the search (mft__cal_search_start, then
 * mft__cal_search_mix) from candidate fit cf's parameters cth without its
 * effect (a compliance handed back to the folds, every branch kept,
 * mft__cal_comply_set): rst its stage, rth its parameters, covariance in
 * R->pm; 1 if it fitted */
static int mft__cal_restricted(mft__cal_run *R, const mft__cal_fit *cf, const double *cth, mft_cal_stage *rst, double *rth)
{
    mft__cal_fit *F = &R->F;
    double t[MFT_CAL_MAX_PARAMS];
    mft__cal_search S;
    memcpy(t, cth, sizeof(double) * (size_t)cf->np);
    /* a compliance handed back to the folds, the branches kept */
    if (cf->use[MFT_CAL_P_COMPLIANCE] && !F->use[MFT_CAL_P_COMPLIANCE] && !mft__cal_comply_set(cf, t, 0.0))
        memcpy(t, cth, sizeof(double) * (size_t)cf->np);
    mft__cal_map(cf, t, F, rth, R->nom);
    mft__cal_search_init(&S, F, R->pm, R->jtj, 0.0);
    (void)mft__cal_search_start(R, &S, rth);
    (void)mft__cal_search_mix(R, &S);
    mft__cal_select(F, 0);
    if (!S.ok) return 0;
    *rst = S.st;
    memcpy(rth, S.th, sizeof(double) * (size_t)F->np);
    return 1;
}

/* the current stage replaced by the same model better fitted (st, th);
 * for the baseline, the "before" figures too */
static void mft__cal_refit_stage(mft__cal_run *R, mft_cal_report *rep, const mft_cal_stage *st, const double *th)
{
    rep->stage[rep->nstage - 1] = *st;
    if (rep->nstage > 1) return;
    rep->rms_before = st->rms;
    rep->rms_before_sd = st->rms_sd;
    memcpy(rep->theta_before_, th, sizeof(double) * (size_t)R->F.np);
}

/* the model refitted by the search (mft__cal_search) from perturbed starts
 * (mft__cal_perturb) and specimen by specimen, the current fit the
 * incumbent: the fit under displacement control has many local optima (a
 * snap one sample early or late). Returns 1 if it moved. */
static int mft__cal_polish(mft__cal_run *R, mft_cal_report *rep, double *th)
{
    mft__cal_fit *F = &R->F;
    mft_cal_stage cur = rep->stage[rep->nstage - 1];
    double tb[MFT_CAL_MAX_PARAMS];
    int s, moved = 0;
    mft__cal_search S;
    if (F->nlaw != 5) return 0;
    mft__cal_search_init(&S, F, R->cov, R->pm, 0.0);
    S.st = cur;
    S.ok = 1;
    memcpy(S.th, th, sizeof(double) * (size_t)F->np);
    memcpy(S.opt[S.nopt++], th, sizeof(double) * (size_t)F->np);
    for (s = 1; s <= 2; ++s) {
        memcpy(tb, th, sizeof(double) * (size_t)F->np);
        mft__cal_perturb(F, tb, s);
        moved |= mft__cal_search_start(R, &S, tb);
    }
    moved |= mft__cal_search_mix(R, &S);
    mft__cal_select(F, 0);
    if (!moved) return 0;
    S.st.effect = cur.effect;
    S.st.z = cur.z;
    memcpy(th, S.th, sizeof(double) * (size_t)F->np);
    rep->rank = S.info.rank;
    rep->cond = S.info.cond;
    mft__cal_refit_stage(R, rep, &S.st, th);
    return 1;
}

/* one round of effect selection: score, refit the best-scored candidates,
 * add the best if it earns its place; ties form a group. Returns 1 if an
 * effect was added. */
static int mft__cal_round(mft__cal_run *R, const mft_cal_opts *opt, mft_cal_report *rep, double *th, int round)
{
    mft__cal_fit *F = &R->F, cf[MFT_CAL_EFFECT_COUNT];
    mft_cal_stage cur = rep->stage[rep->nstage - 1], cst[MFT_CAL_EFFECT_COUNT];
    mft_cal_lsq_info cinfo[MFT_CAL_EFFECT_COUNT];
    mft_cal_stage ref = cur;
    double score[MFT_CAL_EFFECT_COUNT], best_rms = HUGE_VAL, rob_cur, rth[MFT_CAL_MAX_PARAMS];
    int order[MFT_CAL_EFFECT_COUNT], ok[MFT_CAL_EFFECT_COUNT], no = 0, i, k, e, best = -1, refit = 0;
    size_t q = (size_t)R->npmax * R->npmax;
    mft__cal_select(F, 0);
    F->delta = mft__cal_nscale(R);
    rob_cur = mft__cal_obj(R, F, th, -1);
    F->delta = 0.0;
    for (e = 0; e < MFT_CAL_EFFECT_COUNT; ++e) {
        ok[e] = 0;
        score[e] = -1.0;
        if (!rep->applicable[e] || F->use[mft__cal_eff_param[e]]) continue;
        score[e] = mft__cal_score(R, F, th, e);
        order[no++] = e;
    }
    for (i = 1; i < no; ++i) {
        int x = order[i];
        for (k = i - 1; k >= 0 && score[order[k]] < score[x]; --k) order[k + 1] = order[k];
        order[k + 1] = x;
    }
    if (round == 0) for (e = 0; e < MFT_CAL_EFFECT_COUNT; ++e) rep->score[e] = score[e];
    for (k = 0; k < no && k < opt->screen; ++k) {
        e = order[k];
        ok[e] = mft__cal_try(R, th, e, rob_cur, &cf[e], &cst[e], R->cth + (size_t)e * MFT_CAL_MAX_PARAMS,
                             R->ccov + (size_t)e * q, &cinfo[e]);
        if (!ok[e]) continue;
        if (round == 0) rep->tried_rms[e] = cst[e].rms;
        if (e == MFT_CAL_COMPLIANCE)
            mft__cal_comply_record(R, &cf[e], R->cth + (size_t)e * MFT_CAL_MAX_PARAMS, R->ccov + (size_t)e * q, cst[e].rms, cur.rms, 0);
    }
    /* a candidate that passes against the current model may only have
     * found a better optimum of that model: the current model is refitted
     * from each such candidate's law (its effect removed) and every
     * candidate is tested against the best of these fits, the maximum of
     * the model it nests */
    for (k = 0; k < no && k < opt->screen; ++k) {
        mft_cal_stage rs;
        double tt[MFT_CAL_MAX_PARAMS];
        e = order[k];
        if (!ok[e] || !mft__cal_accept(R, &cst[e], cf[e].np, &cur, F->np, rep->ntrain) ||
            !mft__cal_restricted(R, &cf[e], R->cth + (size_t)e * MFT_CAL_MAX_PARAMS, &rs, tt) ||
            !(rs.rss_train < ref.rss_train))
            continue;
        ref = rs;
        ref.effect = cur.effect;
        ref.z = cur.z;
        memcpy(rth, tt, sizeof(double) * (size_t)F->np);
        memcpy(R->rcov, R->pm, sizeof(double) * (size_t)F->np * F->np);
        refit = 1;
    }
    for (k = 0; k < no && k < opt->screen; ++k) {
        e = order[k];
        if (ok[e] && cst[e].rms < best_rms && mft__cal_accept(R, &cst[e], cf[e].np, &ref, F->np, rep->ntrain)) {
            best_rms = cst[e].rms;
            best = e;
        }
    }
    if (best >= 0) {
        /* the drift probe competes with the best candidate: when a trend
         * in time that matters is the larger part of what the current
         * model leaves above the noise (half its robust variance above
         * the floor's at least) and explains, to first order, at least the
         * training sum of squares (residuals clipped at 3 noise SD) that
         * the candidate's refit removed, the residual is not that
         * effect's and nothing is added (CALIBRATION.md section 4) */
        double tss, tsh, trate, gain, tst, sm, s = R->noise_ref;
        int tk;
        tst = mft__cal_trends(R, F, refit ? rth : th, s, R->ratio, 1, &tk, &tss, &tsh, &trate);
        gain = mft__cal_clipped_rss(R, F, refit ? rth : th, s);
        sm = mft__cal_mscale(R, R->rb, F->m); /* the current model's robust scale */
        gain -= mft__cal_clipped_rss(R, &cf[best], R->cth + (size_t)best * MFT_CAL_MAX_PARAMS, s);
        if (mft__cal_trend_matters(tst, tsh, 1) && tsh >= 0.5 * (sm * sm / (s * s) - 1.0) && tss >= gain) {
            rep->trend_won = 1;
            if (refit) { /* the current model, better fitted, is kept */
                memcpy(th, rth, sizeof(double) * (size_t)F->np);
                memcpy(R->cov, R->rcov, sizeof(double) * (size_t)F->np * F->np);
                mft__cal_refit_stage(R, rep, &ref, th);
            }
            (void)mft__cal_resid(F, th, -1, R->rb); /* its predictions back in place */
            return 0;
        }
    }
    if (best < 0 && refit) { /* no effect: the current model, better fitted */
        memcpy(th, rth, sizeof(double) * (size_t)F->np);
        memcpy(R->cov, R->rcov, sizeof(double) * (size_t)F->np * F->np);
        mft__cal_refit_stage(R, rep, &ref, th);
        return 2;
    }
    if (best < 0) return 0;
    {
        /* effects that do as well cannot be told apart with these data */
        mft_cal_group *g = &rep->group[rep->ngroup];
        g->n = 0;
        g->effect[g->n++] = best;
        for (k = 0; k < no && k < opt->screen; ++k) {
            e = order[k];
            if (e == best || !ok[e] || cst[e].rms > 1.05 * best_rms) continue;
            /* a compliance whose C is one direction with k1, k3 fits as
             * well without earning its own z: tied all the same */
            if (!mft__cal_accept(R, &cst[e], cf[e].np, &ref, F->np, rep->ntrain) &&
                !(e == MFT_CAL_COMPLIANCE && R->comply_corr > 0.95))
                continue;
            g->effect[g->n++] = e;
        }
        if (g->n > 1) {
            size_t L = strlen(rep->indistinct), Lg = 0;
            g->experiment[0] = '\0';
            for (i = 1; i < g->n; ++i) {
                const char *sep = g->effect[i] == MFT_CAL_COMPLIANCE && R->comply_corr > 0.95 ? mft__cal_comply_sep
                                                                                              : mft__cal_separate(best, g->effect[i]);
                if (!strstr(g->experiment, sep)) {
                    snprintf(g->experiment + Lg, sizeof g->experiment - Lg, "%s%s", Lg ? "; " : "", sep);
                    Lg = strlen(g->experiment);
                }
                snprintf(rep->indistinct + L, sizeof rep->indistinct - L, "%s%s and %s fit equally well (held-out RMS %.4g vs %.4g); to separate them: %s.",
                         L ? " " : "", mft__cal_effect_names[best], mft__cal_effect_names[g->effect[i]], best_rms,
                         cst[g->effect[i]].rms, sep);
                L = strlen(rep->indistinct);
            }
            rep->ngroup++;
        } else rep->effects_added[rep->n_added++] = best;
    }
    *F = cf[best];
    memcpy(th, R->cth + (size_t)best * MFT_CAL_MAX_PARAMS, sizeof(double) * (size_t)F->np);
    memcpy(R->cov, R->ccov + (size_t)best * q, sizeof(double) * (size_t)F->np * F->np);
    rep->rank = cinfo[best].rank;
    rep->cond = cinfo[best].cond;
    rep->stage[rep->nstage++] = cst[best];
    rep->model_effects[rep->n_model++] = best;
    return 1;
}

/* what the fitted model says about the protocol: snaps it went through,
 * samples on each branch, and which law values the data cannot fix */
static void mft__cal_identify(mft__cal_run *R, mft_cal_report *rep, const double *th)
{
    mft__cal_fit *F = &R->F;
    const mft_cal_data *d = F->d;
    int tr, i, j, nf = F->folds, maxlen = 0, nopen = 0, nspin = 0, opens = 0, closes = 0;
    double *w, *y, fmin_open = HUGE_VAL, Lc = 2.0 * MFT__PI * F->R;
    size_t L;
    rep->not_identified[0] = '\0';
    rep->n_unident = 0;
    if (F->nlaw == 1) {
        snprintf(rep->not_identified, sizeof rep->not_identified,
                 "k2, k3, l1, l2: no fold snapped in these data, the law is linear as far as they go");
        rep->n_unident = 4;
    }
    if (F->nlaw != 5 || (F->opt && F->opt->forward)) return;
    for (tr = 0; tr < d->ntrial; ++tr)
        if (d->trial_start[tr + 1] - d->trial_start[tr] > maxlen) maxlen = d->trial_start[tr + 1] - d->trial_start[tr];
    w = (double *)MFT_MALLOC(sizeof(double) * (size_t)maxlen * (size_t)(nf + 1), R->ctx);
    if (!w) { R->nomem = 1; return; }
    y = w + (size_t)maxlen * nf;
    for (tr = 0; tr < d->ntrial; ++tr) {
        int a = d->trial_start[tr], n = d->trial_start[tr + 1] - a;
        mft_cft_model m;
        if (mft__cal_model(F, th, d->trial_spec[tr], &m) || mft__cal_sim_trial(F, th, tr, y, w)) continue;
        for (i = 0; i < n; ++i)
            for (j = 0; j < nf; ++j) {
                double wij = w[(size_t)i * nf + j], Fi = F->control ? y[i] : F->xin[a + i];
                int ph = wij > 0.0 ? mft_law_phase(&m.law, wij - m.effect[MFT_CAL_P_REST_OFFSET]) : 0;
                int pp = i ? (w[(size_t)(i - 1) * nf + j] > 0.0 ? mft_law_phase(&m.law, w[(size_t)(i - 1) * nf + j] - m.effect[MFT_CAL_P_REST_OFFSET]) : 0) : ph;
                if (ph == 2) { ++nopen; if (Fi / Lc < fmin_open) fmin_open = Fi / Lc; }
                if (ph == 1) ++nspin;
                if (pp == 0 && ph > 0) ++opens;
                if (pp == 2 && ph < 2) ++closes;
            }
    }
    MFT_FREE(w, R->ctx);
    rep->n_open_snaps = opens;
    rep->n_close_snaps = closes;
    rep->n_spinodal = nspin;
    rep->f2_bound = 0;
    L = 0;
    if (nopen == 0) {
        snprintf(rep->not_identified, sizeof rep->not_identified, "k3, w_open, f2 (no fold is ever open in the fitted model)");
        rep->n_unident = 3;
        return;
    }
    if (closes == 0) {
        rep->f2_bound = 1;
        rep->f2_bound_value = fmin_open;
        snprintf(rep->not_identified, sizeof rep->not_identified,
                 "f2, hence l2 and k2: no fold closes again in these data (no contraction through the second instability), "
                 "f2 is only bounded: f2 < %.4g N/mm; record contraction trials from the open state", fmin_open);
        rep->n_unident = 3;
        L = strlen(rep->not_identified);
    }
    if (F->control == 0 && nspin == 0 && L + 2 < sizeof rep->not_identified)
        snprintf(rep->not_identified + L, sizeof rep->not_identified - L,
                 "%sk2 is interpolated between the two instabilities (force control never holds a fold on the spinodal)",
                 L ? "; " : "");
}

/* the fitted parameters that are no measurement (pstate), named in
 * not_identified with the reason: held by the fit, or a snap force that
 * the trials of a specimen only bound */
static void mft__cal_sd_note(mft_cal_report *rep, const mft_cal_data *d, const mft__cal_fit *F, const int (*bnd)[2])
{
    char held[120] = "";
    int i, s, k;
    size_t L;
    for (i = 0; i < rep->np; ++i) {
        if (rep->pstate[i] != MFT_CAL_SD_HELD || strncmp(rep->pname[i], "dev_", 4) == 0) continue;
        L = strlen(held);
        snprintf(held + L, sizeof held - L, "%s%s", L ? ", " : "", rep->pname[i]);
    }
    L = strlen(rep->not_identified);
    if (held[0])
        snprintf(rep->not_identified + L, sizeof rep->not_identified - L,
                 "%s%s: held fixed by the fit (with a rate effect the specimens' snap forces move, not the population's), "
                 "no SD", L ? "; " : "", held);
    for (k = 0; k < 2; ++k) {
        int n = 0;
        for (s = 0; s < (F->nd == 5 ? F->nspec : 1); ++s) {
            double tl[5];
            if (!bnd[s][k]) continue;
            mft__cal_law_values(F, rep->theta_after_, F->nd == 5 ? s : -1, tl);
            L = strlen(rep->not_identified);
            snprintf(rep->not_identified + L, sizeof rep->not_identified - L, "%s%s%d (%s %.4g)",
                     n ? ", " : L ? "; " : "", n ? "" : k ? "f2 of specimen " : "f1 of specimen ",
                     F->nd == 5 ? d->spec_id[s] : d->spec_id[0], k ? "<=" : ">=", tl[k ? 4 : 1]);
            ++n;
        }
        L = strlen(rep->not_identified);
        if (n)
            snprintf(rep->not_identified + L, sizeof rep->not_identified - L,
                     " N/mm only bounded: the trials end before that snap");
    }
}

/* law values of the median over specimens that depend on a parameter the
 * data do not fix (infinite spec_se) are named in not_identified */
static void mft__cal_unfixed(mft_cal_report *rep)
{
    static const char *const ln[5] = {"k1", "k2", "k3", "l1", "l2"};
    char names[40] = "";
    int k;
    size_t L;
    for (k = 0; k < 5 && rep->spec_n >= 2; ++k)
        if (!mft__finite(rep->spec_se[k]) && !strstr(rep->not_identified, ln[k])) {
            L = strlen(names);
            snprintf(names + L, sizeof names - L, "%s%s", L ? ", " : "", ln[k]);
            rep->n_unident++;
        }
    if (!names[0]) return;
    L = strlen(rep->not_identified);
    snprintf(rep->not_identified + L, sizeof rep->not_identified - L,
             "%s%s: a parameter they depend on is not fixed by these data", L ? "; " : "", names);
}

/* a series compliance C the data cannot tell from softer folds (on a
 * stable branch n/(Lc k) + C is all they see; only the snaps, where k2
 * and C interact, separate them): said in not_identified, whether the
 * loop left C out, tied it or kept it */
static void mft__cal_comply_note(mft__cal_run *R, mft_cal_report *rep, const double *th)
{
    size_t L = strlen(rep->not_identified);
    if (R->F.use[MFT_CAL_P_COMPLIANCE])
        mft__cal_comply_record(R, &R->F, th, R->cov, rep->stage[rep->nstage - 1].rms, rep->stage[rep->nstage - 1].rms, 1);
    if (!(R->comply_corr > 0.95) || R->comply_rms < 0.0) return;
    if (R->F.use[MFT_CAL_P_COMPLIANCE]) {
        snprintf(rep->not_identified + L, sizeof rep->not_identified - L,
                 "%sk1, k2, k3, l1, l2 and compliance_C separately (the snap forces and the open rest length are "
                 "fixed): |corr(C, k)| %.3f and C = %.3g mm/N moves by more than 5 %% of the fold compliance "
                 "n/(Lc k1) within 1 SD; to separate them: %s",
                 L ? "; " : "", R->comply_corr, R->comply_C, mft__cal_comply_sep);
        return;
    }
    snprintf(rep->not_identified + L, sizeof rep->not_identified - L,
             "%sk1, k2, k3, l1, l2 and compliance_C separately (the snap forces and the open rest length are fixed): "
             "a series spring is softer folds on the stable branches (|corr(C, k)| %.3f; C = %.3g mm/N fits with "
             "held-out RMS %.4g against %.4g %s without), only n/(Lc k) + C is fixed; to separate them: %s",
             L ? "; " : "", R->comply_corr, R->comply_C, R->comply_rms, R->comply_cur, rep->rms_unit, mft__cal_comply_sep);
}

/* final noise estimate, verdict */
static void mft__cal_finish(mft__cal_run *R, mft_cal_report *rep, const double *th)
{
    mft__cal_fit *F = &R->F;
    mft_cal_stage fin = rep->stage[rep->nstage - 1];
    double sd, rho, ratio, ref, tss, neff;
    char names[200];
    const char *what = rep->ntest > 0 ? "held-out" : "in-sample", *unit = rep->rms_unit;
    size_t L;
    int i, top;
    top = mft__cal_noise_of(R, th, 1, &sd, &rho);
    if (sd > 0.0) { rep->noise_floor = sd; rep->noise_rho = rho; }
    ref = rep->noise_declared >= 0.0 ? rep->noise_declared : rep->noise_floor;
    ratio = ref > 0.0 ? fin.rms / ref : HUGE_VAL;
    rep->rms_after = fin.rms;
    rep->rms_after_sd = fin.rms_sd;
    rep->np_after_ = F->np;
    memcpy(rep->theta_after_, th, sizeof(double) * (size_t)F->np);
    for (i = 0; i < MFT_CAL_P_COUNT; ++i) { rep->use_after_[i] = F->use[i]; rep->use_before_[i] = 0; }
    for (i = 0; i < 5; ++i) rep->dscale_[i] = F->dscale[i];
    {
        double step[MFT_CAL_MAX_PARAMS], tb[MFT_CAL_MAX_PARAMS];
        int bnd[MFT_CAL_MAX_SPEC][2];
        memcpy(tb, th, sizeof(double) * (size_t)F->np);
        mft__cal_steps(R, F, tb, step);
        mft__cal_snap_bounds(R, F, tb, rep->noise_floor * rep->noise_floor, bnd);
        mft__cal_fill_params(rep, F->d, F, th, R->cov, step, (const int (*)[2])bnd);
        mft__cal_identify(R, rep, th);
        mft__cal_sd_note(rep, F->d, F, (const int (*)[2])bnd);
    }
    mft__cal_unfixed(rep);
    mft__cal_comply_note(R, rep, th);
    names[0] = '\0';
    for (i = 0; i < rep->n_model; ++i) {
        int e = rep->model_effects[i], k, g = -1;
        for (k = 0; k < rep->ngroup; ++k) if (rep->group[k].effect[0] == e) g = k;
        L = strlen(names);
        if (g < 0) snprintf(names + L, sizeof names - L, "%s%s", i ? ", " : "", mft__cal_effect_names[e]);
        else {
            snprintf(names + L, sizeof names - L, "%sone of {", i ? ", " : "");
            for (k = 0; k < rep->group[g].n; ++k) {
                L = strlen(names);
                snprintf(names + L, sizeof names - L, "%s%s", k ? ", " : "", mft__cal_effect_names[rep->group[g].effect[k]]);
            }
            L = strlen(names);
            snprintf(names + L, sizeof names - L, "}");
        }
    }
    /* the probe's n_eff from the reported floor's correlation (the loop's
     * can be the lag-1/2 value of slow noise beside white noise) */
    neff = top || !(rep->noise_rho > 0.0) ? 1.0 : (1.0 - rep->noise_rho) / (1.0 + rep->noise_rho);
    rep->trend_stat = mft__cal_trends(R, F, th, ref, neff, top, &rep->trend_kind, &tss, &rep->trend_share, &rep->trend_rate);
    rep->trend_found = mft__cal_trend_matters(rep->trend_stat, rep->trend_share, top);
    rep->unexplained = ratio > 1.3 || rep->trend_found;
    if (rep->trend_found) {
        int nw = snprintf(rep->verdict, sizeof rep->verdict,
                 "unexplained%s%s%s: a trend in time within the trials remains (%s %.3g %s/%s from each trial's start, "
                 "%.2f noise variances per sample, statistic %.3g; drift is outside the "
                 "effect list%s); %s RMS %.3g %s = %.2f x noise floor %.3g %s",
                 rep->n_model ? " (partly explained by " : "", rep->n_model ? names : "", rep->n_model ? ")" : "",
                 rep->trend_kind ? "in the controlled input," : "in the measured channel,", rep->trend_rate,
                 rep->trend_kind ? (F->control ? "mm" : "N") : unit, F->d->col[MFT_CAL_COL_T] ? "s" : "sample",
                 rep->trend_share, rep->trend_stat,
                 rep->trend_won ? "; it beat the best candidate, not added" : "", what,
                 fin.rms, unit, ratio, ref, unit);
        if (nw >= (int)sizeof rep->verdict) memcpy(rep->verdict + sizeof rep->verdict - 4, "...", 4); /* cut: say so */
    } else if (!rep->unexplained)
        snprintf(rep->verdict, sizeof rep->verdict,
                 "%s%s: %s RMS %.3g %s = %.2f x noise floor %.3g %s; residual whiteness p = %.2g",
                 rep->n_model ? "explained after adding " : "no effect needed", names, what, fin.rms, unit, ratio, ref, unit,
                 fin.white_p);
    else
        snprintf(rep->verdict, sizeof rep->verdict,
                 "unexplained%s%s%s: %s RMS %.3g %s = %.2f x noise floor %.3g %s remains structured "
                 "(whiteness p = %.2g) and no candidate effect explains it",
                 rep->n_model ? " (partly explained by " : "", rep->n_model ? names : "", rep->n_model ? ")" : "", what, fin.rms,
                 unit, ratio, ref, unit, fin.white_p);
    if (rep->ngroup) {
        L = strlen(rep->verdict);
        snprintf(rep->verdict + L, sizeof rep->verdict - L,
                 "; the attribution is ambiguous: effects that fit equally are listed as indistinguishable");
    }
}

/* The one place where calibration options are resolved: zero fields take
 * the defaults of mft_cal_opts_default(); a field out of range is refused
 * with msg naming it. */
static int mft__cal_resolve(mft_cal_opts *o, char *msg)
{
    if (o->max_rounds == 0) o->max_rounds = 3;
    if (o->screen == 0) o->screen = MFT_CAL_EFFECT_COUNT;
    if (o->max_iter == 0) o->max_iter = 20;
    if (o->min_gain == 0.0) o->min_gain = 0.05;
    if (o->bootstrap == 0) o->bootstrap = 200;
    if (o->seed == 0u) o->seed = 12345u;
    if (o->huber == 0.0) o->huber = 3.0;
    if (!(o->huber >= 1.0 && o->huber <= 10.0))
        return mft__fail(msg, MFT_ERR_ARG, "mft_cal_opts.huber = %g: need 0 (default 3) or a value in [1, 10]", o->huber);
    if (o->max_rounds < 0 || o->max_rounds > MFT_CAL_EFFECT_COUNT)
        return mft__fail(msg, MFT_ERR_ARG, "mft_cal_opts.max_rounds = %d: need 0 (default 3) .. %d", o->max_rounds,
                         (int)MFT_CAL_EFFECT_COUNT);
    if (o->screen < 0 || o->screen > MFT_CAL_EFFECT_COUNT)
        return mft__fail(msg, MFT_ERR_ARG, "mft_cal_opts.screen = %d: need 0 (all) .. %d", o->screen,
                         (int)MFT_CAL_EFFECT_COUNT);
    if (o->max_iter < 0 || o->max_iter > 1000)
        return mft__fail(msg, MFT_ERR_ARG, "mft_cal_opts.max_iter = %d: need 0 (default 20) .. 1000", o->max_iter);
    if (!(o->min_gain > 0.0 && o->min_gain < 1.0))
        return mft__fail(msg, MFT_ERR_ARG, "mft_cal_opts.min_gain = %g: need 0 (default 0.05) or a value in (0, 1)",
                         o->min_gain);
    if (o->bootstrap < 0 || o->bootstrap > 100000)
        return mft__fail(msg, MFT_ERR_ARG, "mft_cal_opts.bootstrap = %d: need 0 (default 200) .. 100000", o->bootstrap);
    if (!(o->mft_max_dF >= 0.0) || !mft__finite(o->mft_max_dF))
        return mft__fail(msg, MFT_ERR_ARG, "mft_cal_opts.mft_max_dF = %g: need 0 (default 0.02 N) or a finite value > 0",
                         o->mft_max_dF);
    return MFT_OK;
}

MFT__DEF mft_result mft_cal_opts_resolve(const mft_cal_opts *in, mft_cal_opts *out, char *msg)
{
    mft_cal_opts o;
    int st;
    if (msg) msg[0] = 0;
    if (!out) return mft__fail(msg, MFT_ERR_ARG, "mft_cal_opts_resolve: out is NULL");
    if (in) o = *in; else memset(&o, 0, sizeof o);
    if ((st = mft__cal_resolve(&o, msg)) != MFT_OK) return (mft_result)st;
    *out = o;
    return MFT_OK;
}

MFT__DEF mft_result mft_cal_run(const mft_cal_data *d, const mft_cal_opts *opt_in, mft_cal_report *rep)
{
    mft_cal_opts opt = opt_in ? *opt_in : mft_cal_opts_default();
    mft__cal_run R;
    mft__cal_fit *F = &R.F;
    int e, rc, nlaw = 0, round, *rset, *roff, mftb;
    double *mem, *pred, *tmp, *raw, th[MFT_CAL_MAX_PARAMS], sd, rho;
    mft_cal_lsq_info info;
    mft__cal_mftfw W;
    if (!rep) return MFT_ERR_ARG;
    memset(rep, 0, sizeof *rep);
    rep->noise_declared = -1.0;
    snprintf(rep->rms_unit, sizeof rep->rms_unit, "%s", d && d->control == 1 ? "N" : "mm");
    rep->control = d && d->control == 1;
    {
        char m[MFT_MSG_LEN];
        if ((rc = mft__cal_resolve(&opt, m)) != MFT_OK) {
            snprintf(rep->msg, sizeof rep->msg, "%s", m);
            return (mft_result)rc;
        }
    }
    rc = mft__cal_check(d, &opt, rep->msg, sizeof rep->msg);
    if (rc) return (mft_result)(rc);
    mftb = d->structure == 1 && !opt.forward;
    memset(&R, 0, sizeof R);
    R.ctx = opt.alloc_ctx;
    R.max_iter = opt.max_iter;
    R.huber = opt.huber;
    R.hbeta = mft__cal_hbeta(opt.huber);
    R.comply_rms = -1.0;
    mem = mft__cal_alloc(&R, d, opt.alloc_ctx, &pred, &tmp, &raw, &rset, &roff);
    if (!mem) { snprintf(rep->msg, sizeof rep->msg, "out of memory for %d samples", d->n); return MFT_ERR_NOMEM; }
    (void)mft__cal_mft_install(d, &opt, &W, raw);
    rep->noise_declared = d->noise_sd;
    if (mftb) { rep->is_mft = 1; rep->mft_helic = W.base.helic; }
    rc = mft__cal_start(&R, d, &opt, rep, mftb, th, &nlaw);
    if (rc) { MFT_FREE(mem, opt.alloc_ctx); return (mft_result)(rc); }
    mft__cal_setup(d, F, nlaw, rset, roff, pred, tmp, &opt);
    F->memo = &R.memo;
    mft__cal_dscales(F, th);
    rep->nlaw_ = nlaw;
    mft__cal_select(F, 1);
    rep->ntest = F->m;
    mft__cal_select(F, 0);
    rep->ntrain = F->m;
    mft__cal_scales(&R, d, th);
    R.noise_ref = d->noise_sd >= 0.0 ? d->noise_sd : mft__cal_noise_rough(d, F->ymeas, R.r);
    F->sigma = R.noise_ref > 0.0 ? R.noise_ref : 1e-3;
    R.rho = 0.0;
    R.ratio = 1.0;
    for (e = 0; e < MFT_CAL_EFFECT_COUNT; ++e) { rep->applicable[e] = 1; rep->tried_rms[e] = -1.0; }
    if (!d->col[MFT_CAL_COL_T]) rep->applicable[MFT_CAL_DAMPING] = rep->applicable[MFT_CAL_CREEP] = 0;
    if (F->gsign == 0.0) rep->applicable[MFT_CAL_GRAVITY] = 0;
    if (mftb)
        for (e = 0; e < MFT_CAL_EFFECT_COUNT; ++e) rep->applicable[e] = e == MFT_CAL_COMPLIANCE || e == MFT_CAL_SENSOR_OFFSET;
    rc = mft__cal_baseline(&R, rep, th, &info);
    if (rc) { MFT_FREE(mem, opt.alloc_ctx); return (mft_result)(rc); }
    /* the noise floor from the baseline residual; it sets the robust scale,
     * the prior rows and the effective sample size from here on */
    mft__cal_noise_of(&R, th, 0, &sd, &rho);
    rep->noise_floor = sd;
    rep->noise_rho = rho;
    if (d->noise_sd < 0.0 && sd > 0.0) R.noise_ref = sd;
    F->sigma = R.noise_ref > 0.0 ? R.noise_ref : 1e-3;
    /* a correlation at the top of the bracket is smooth misfit, not noise:
     * the samples then count as independent (as the white-noise sd does) */
    R.rho = rho > 0.0 && rho < 0.9499 ? rho : 0.0;
    R.ratio = (1.0 - R.rho) / (1.0 + R.rho);
    rep->n_eff_ratio = R.ratio;
    mft__cal_select(F, 0);
    rep->stage[0].bic = mft__cal_bic(&R, F, rep->stage[0].rss_train);
    for (round = 0; round < opt.max_rounds; ++round) {
        if (rep->stage[rep->nstage - 1].rms <= 1.1 * R.noise_ref) break; /* nothing left above the noise */
        if (!mft__cal_round(&R, &opt, rep, th, round)) break;
        /* the noise floor again from the residual of the better model (the
         * baseline's can hold misfit); the prior rows keep their scale */
        mft__cal_noise_of(&R, th, 0, &sd, &rho);
        if (d->noise_sd < 0.0 && sd > 0.0 && sd < R.noise_ref) R.noise_ref = sd;
    }
    if (rep->stage[rep->nstage - 1].rms > 1.1 * R.noise_ref) (void)mft__cal_polish(&R, rep, th);
    mft__cal_comply_probe(&R, rep, th);
    mft__cal_finish(&R, rep, th);
    MFT_FREE(mem, opt.alloc_ctx);
    if (R.nomem) {
        snprintf(rep->msg, sizeof rep->msg, "out of memory during the fit (a candidate's allocation failed)");
        return MFT_ERR_NOMEM;
    }
    return MFT_OK;
}

MFT__DEF mft_result mft_cal_predict(const mft_cal_data *d, const mft_cal_report *rep,
                             const mft_cal_opts *opt, int which, double *u, int *is_heldout)
{
    mft__cal_fit F;
    int tr, *rset, *roff, maxlen = 0, use0[MFT_CAL_P_COUNT], p, rc = MFT_OK, i;
    double *tmp;
    mft_cal_opts o = opt ? *opt : mft_cal_opts_default();
    mft__cal_mftfw W;
    if (!d || !rep || !u || (!rep->nlaw_ && !rep->is_mft)) return MFT_ERR_ARG;
    for (tr = 0; tr < d->ntrial; ++tr)
        if (d->trial_start[tr + 1] - d->trial_start[tr] > maxlen) maxlen = d->trial_start[tr + 1] - d->trial_start[tr];
    tmp = (double *)MFT_MALLOC(sizeof(double) * ((size_t)maxlen + 3 * (size_t)d->n + 5 * (size_t)d->ntrial + 4), o.alloc_ctx);
    if (!tmp) return MFT_ERR_NOMEM;
    (void)mft__cal_mft_install(d, &o, &W, tmp + maxlen);
    rset = (int *)(tmp + maxlen + 2 * (size_t)d->n + 3 * (size_t)d->ntrial);
    roff = rset + d->n;
    mft__cal_setup(d, &F, rep->nlaw_, rset, roff, u, tmp, &o);
    for (p = 0; p < 5; ++p) F.dscale[p] = rep->dscale_[p] > 0.0 ? rep->dscale_[p] : 1.0;
    for (p = 0; p < MFT_CAL_P_COUNT; ++p) use0[p] = which ? rep->use_after_[p] : 0;
    mft__cal_layout(&F, use0);
    for (tr = 0; tr < d->ntrial && rc == MFT_OK; ++tr)
        rc = mft__cal_sim_trial(&F, which ? rep->theta_after_ : rep->theta_before_, tr, u + d->trial_start[tr], NULL);
    if (is_heldout) for (i = 0; i < d->n; ++i) is_heldout[i] = rset[i];
    MFT_FREE(tmp, o.alloc_ctx);
    return (mft_result)(rc);
}

/* ---- >>calibration-report ----------------------------------------------- */
typedef struct mft__cal_sb { char *buf; size_t cap, len; } mft__cal_sb;

#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
static void mft__cal_put(mft__cal_sb *sb, const char *fmt, ...)
{
    va_list ap;
    int n;
    char *dst = (sb->buf && sb->len < sb->cap) ? sb->buf + sb->len : NULL;
    size_t room = dst ? sb->cap - sb->len : 0;
    va_start(ap, fmt);
    n = vsnprintf(dst, room, fmt, ap);
    va_end(ap);
    if (n > 0) sb->len += (size_t)n;
}

static void mft__cal_put_str(mft__cal_sb *sb, const char *s)
{
    mft__cal_put(sb, "\"");
    for (; *s; ++s) {
        if (*s == '"' || *s == '\\') mft__cal_put(sb, "\\%c", *s);
        else if ((unsigned char)*s < 32) mft__cal_put(sb, " ");
        else mft__cal_put(sb, "%c", *s);
    }
    mft__cal_put(sb, "\"");
}

/* mft_cal_report.pstate in the text report and the JSON ("sd_status") */
static const char *const mft__cal_sd_states[5] = {"measured", "held fixed by the fit", "lower bound",
                                                   "upper bound", "moves no residual"};

/* JSON numbers are "C"-locale by definition: whatever decimal separator
 * the caller's locale gives printf becomes '.' */
static void mft__cal_put_num(mft__cal_sb *sb, double v)
{
    char b[40];
    int i;
    if (!(mft__finite(v) && fabs(v) < 1e299)) { mft__cal_put(sb, "null"); return; }
    snprintf(b, sizeof b, "%.6g", v);
    for (i = 0; b[i]; ++i)
        if (!(b[i] >= '0' && b[i] <= '9') && b[i] != '-' && b[i] != '+' && b[i] != 'e' && b[i] != 'E') b[i] = '.';
    mft__cal_put(sb, "%s", b);
}

static void mft__cal_put_effects(mft__cal_sb *sb, const int *e, int n)
{
    int i;
    mft__cal_put(sb, "[");
    for (i = 0; i < n; ++i) {
        mft__cal_put(sb, "%s", i ? ", " : "");
        mft__cal_put_str(sb, mft_cal_effect_name(e[i]));
    }
    mft__cal_put(sb, "]");
}

MFT__DEF size_t mft_cal_report_text(const mft_cal_report *rep, const mft_cal_data *d, char *buf, size_t cap)
{
    static const char *const s10n[5] = {"k1 [N/mm^2]", "k2 [N/mm^2]", "k3 [N/mm^2]", "l1 [mm]", "l2 [mm]"};
    mft__cal_sb sb;
    int i, e;
    const char *U;
    sb.buf = buf; sb.cap = cap; sb.len = 0;
    if (buf && cap) buf[0] = '\0';
    if (!rep) return 0;
    mft__cal_put(&sb, "== mft calibration report ==\n");
    if (d) {
        mft__cal_put(&sb, "data: %d samples, %d trials, %d specimens, %s, %s %d, R %g mm, gravity %s\n",
                     d->n, d->ntrial, d->nspec, d->structure ? "mft" : "cft", d->structure ? "modules" : "folds",
                     d->structure ? d->modules : d->folds, d->R,
                     d->gravity == 1 ? "free_end_down" : d->gravity == 2 ? "free_end_up" : d->gravity == 3 ? "horizontal" : "none");
        for (i = 0; i < d->nignored && i < MFT_CAL_MAX_IGNORED; ++i)
            mft__cal_put(&sb, "ignored: %s\n", d->ignored[i]);
        if (d->nignored > MFT_CAL_MAX_IGNORED)
            mft__cal_put(&sb, "ignored: ... %d more\n", d->nignored - MFT_CAL_MAX_IGNORED);
        for (i = 0, e = 0; d->trial_stepwise && i < d->ntrial; ++i) e += d->trial_stepwise[i] != 0;
        if (e)
            mft__cal_put(&sb, "command: stepwise in %d of %d trials (the command key): the input of each sample held "
                         "over the interval that ends at it\n", e, d->ntrial);
    }
    if (rep->msg[0]) mft__cal_put(&sb, "error: %s\n", rep->msg);
    if (d && d->structure == 1)
        mft__cal_put(&sb, "MFT: %d modules, R %g mm, l %g mm, beta %g deg (0 = core default)\n", d->modules, d->R, d->l,
                     d->beta_deg);
    if (rep->is_mft) {
        mft__cal_put(&sb, "\nMFT comparison: the quasi-static MFT of the core built from the given laws (held fixed):\n");
        if (rep->law.nseg == 3)
            mft__cal_put(&sb, "  circular law k = [%.4f, %.4f, %.4f] N/mm^2, breakpoints [%.4f, %.4f] mm\n", rep->law.k[0],
                         rep->law.k[1], rep->law.k[2], rep->law.brk[0], rep->law.brk[1]);
        else if (rep->law.nseg >= 1)
            mft__cal_put(&sb, "  circular law %d segments, k[0] = %.4f N/mm^2\n", rep->law.nseg, rep->law.k[0]);
        mft__cal_put(&sb, "  helical law  k = %.4f N/mm^2%s\n", rep->mft_helic.k[0],
                     rep->mft_helic.nseg == 1 ? " (linear)" : " (first segment)");
        mft__cal_put(&sb, "  baseline = that MFT with no effect (and specimen force scales when trials repeat)\n");
    }
    if (rep->s10_ok) {
        mft__cal_put(&sb, "\nS10 calibration (%s law, median over %d %s, bootstrap SD):\n",
                     rep->s10_trilinear ? "trilinear" : "linear", rep->s10_units,
                     d && d->nspec >= 3 ? "specimens" : "trials");
        for (i = 0; i < (rep->s10_trilinear ? 5 : 1); ++i) {
            if (rep->s10_sd[i] >= 0.0)
                mft__cal_put(&sb, "  %-12s %9.4f +- %.4f\n", s10n[i], rep->s10_p[i], rep->s10_sd[i]);
            else
                mft__cal_put(&sb, "  %-12s %9.4f (no uncertainty: fewer than 3 units)\n", s10n[i], rep->s10_p[i]);
        }
        if (rep->s10_trilinear)
            mft__cal_put(&sb, "  instability forces per length f1 = %.4f, f2 = %.4f N/mm; covariance rank %d/5; "
                              "open-branch LSQ condition %.3g\n",
                         rep->s10_f1, rep->s10_f2, rep->s10_rank, rep->s10_cond);
        if (rep->s10_f2_bound)
            mft__cal_put(&sb, "  note: some trials never snapped closed; f2 there is an upper bound only\n");
    }
    if (!rep->nstage) return sb.len;
    U = rep->rms_unit[0] ? rep->rms_unit : "mm";
    mft__cal_put(&sb, "\nmodel-based fit (%s control, residual in %s): %d baseline starts converged, held-out RMS "
                      "spread over them %.2g %%\n", rep->control ? "displacement" : "force", rep->control ? "F" : "u",
                 rep->nstart, 100.0 * rep->start_spread);
    if (rep->ntest > 0)
        mft__cal_put(&sb, "residual loop: %d training / %d held-out samples (blocks in time within every trial)\n",
                     rep->ntrain, rep->ntest);
    else
        mft__cal_put(&sb, "\nresidual loop: %d samples, one trial only: nothing can be held out, "
                          "every RMS below is in-sample (record more trials)\n", rep->ntrain);
    mft__cal_put(&sb, "noise floor: %.4g %s from the model residual (lag-1 correlation %.2f)", rep->noise_floor, U, rep->noise_rho);
    if (rep->noise_declared >= 0.0) mft__cal_put(&sb, ", %.4g %s declared", rep->noise_declared, U);
    mft__cal_put(&sb, "; effective sample size %.2f x N\n", rep->n_eff_ratio);
    mft__cal_put(&sb, "candidate signatures (share of the baseline training residual, first order):\n");
    for (e = 0; e < MFT_CAL_EFFECT_COUNT; ++e) {
        if (!rep->applicable[e]) { mft__cal_put(&sb, "  %-14s not applicable to these data\n", mft_cal_effect_name(e)); continue; }
        mft__cal_put(&sb, "  %-14s score %.3f", mft_cal_effect_name(e), rep->score[e]);
        if (rep->tried_rms[e] >= 0.0) mft__cal_put(&sb, "   refitted: held-out RMS %.4g %s", rep->tried_rms[e], U);
        mft__cal_put(&sb, "\n");
    }
    mft__cal_put(&sb, "stages (held-out RMS +- spread over trials):\n");
    for (i = 0; i < rep->nstage; ++i) {
        const mft_cal_stage *s = &rep->stage[i];
        mft__cal_put(&sb, "  %-16s RMS %.4g +- %.3g %s  BIC %.1f  whiteness p %.2g", i ? mft_cal_effect_name(s->effect) : "baseline",
                     s->rms, s->rms_sd, U, s->bic, s->white_p);
        if (i) mft__cal_put(&sb, "  |z| %.1f", s->z);
        mft__cal_put(&sb, "\n");
    }
    mft__cal_put(&sb, "effects added:");
    for (i = 0; i < rep->n_added; ++i) mft__cal_put(&sb, " %s", mft_cal_effect_name(rep->effects_added[i]));
    if (!rep->n_added) mft__cal_put(&sb, " none");
    for (i = 0; i < rep->ngroup; ++i) {
        int k;
        mft__cal_put(&sb, "\nindistinguishable group:");
        for (k = 0; k < rep->group[i].n; ++k) mft__cal_put(&sb, " %s", mft_cal_effect_name(rep->group[i].effect[k]));
        mft__cal_put(&sb, " (the model carries %s; to separate them: %s)", mft_cal_effect_name(rep->group[i].effect[0]),
                     rep->group[i].experiment);
    }
    mft__cal_put(&sb, "\nheld-out RMS before %.4g %s, after %.4g %s\n", rep->rms_before, U, rep->rms_after, U);
    mft__cal_put(&sb, "fitted parameters (SD from the covariance, scaled by s^2 and N/n_eff; rank %d, condition %.3g):\n",
                 rep->rank, rep->cond);
    for (i = 0; i < rep->np; ++i)
        if (rep->pstate[i] == MFT_CAL_SD_OK)
            mft__cal_put(&sb, "  %-18s %12.6g +- %.3g\n", rep->pname[i], rep->pval[i], rep->psd[i]);
        else
            mft__cal_put(&sb, "  %-18s %12.6g    (%s, not identified)\n", rep->pname[i], rep->pval[i],
                         mft__cal_sd_states[rep->pstate[i]]);
    if (rep->law.nseg == 3)
        mft__cal_put(&sb, "  law: k = [%.4f, %.4f, %.4f] N/mm^2, breakpoints [%.4f, %.4f] mm\n", rep->law.k[0],
                     rep->law.k[1], rep->law.k[2], rep->law.brk[0], rep->law.brk[1]);
    if (rep->spec_n > 1) {
        mft__cal_put(&sb, "  per specimen (median +- SD over %d): k1 %.4f +- %.4f, k2 %.4f +- %.4f, k3 %.4f +- %.4f N/mm^2, "
                          "l1 %.4f +- %.4f, l2 %.4f +- %.4f mm\n", rep->spec_n, rep->spec_p[0], rep->spec_sd[0], rep->spec_p[1],
                     rep->spec_sd[1], rep->spec_p[2], rep->spec_sd[2], rep->spec_p[3], rep->spec_sd[3], rep->spec_p[4], rep->spec_sd[4]);
        mft__cal_put(&sb, "  uncertainty of those medians (fit covariance): k1 %.3g, k2 %.3g, k3 %.3g N/mm^2, l1 %.3g, l2 %.3g mm\n",
                     rep->spec_se[0], rep->spec_se[1], rep->spec_se[2], rep->spec_se[3], rep->spec_se[4]);
    }
    mft__cal_put(&sb, "fitted model: %d fold openings, %d closings, %d fold-samples on the negative-stiffness segment\n",
                 rep->n_open_snaps, rep->n_close_snaps, rep->n_spinodal);
    if (rep->not_identified[0]) mft__cal_put(&sb, "not identified: %s\n", rep->not_identified);
    if (rep->indistinct[0]) mft__cal_put(&sb, "indistinguishable: %s\n", rep->indistinct);
    mft__cal_put(&sb, "drift probe (a trend in time from each trial's start, outside the effect list): in the %s, %.3g %s/%s, "
                      "%.3g noise variances per sample, statistic %.3g (chi-squared, 1 dof): %s\n",
                 rep->trend_kind ? "controlled input" : "measured channel", rep->trend_rate,
                 rep->trend_kind ? (rep->control ? "mm" : "N") : rep->rms_unit, d && d->col[MFT_CAL_COL_T] ? "s" : "sample",
                 rep->trend_share, rep->trend_stat, rep->trend_found ? "present" : "not found");
    mft__cal_put(&sb, "verdict: %s\n", rep->verdict);
    return sb.len;
}

MFT__DEF size_t mft_cal_report_json(const mft_cal_report *rep, char *buf, size_t cap)
{
    mft__cal_sb sb;
    int i, e;
    sb.buf = buf; sb.cap = cap; sb.len = 0;
    if (buf && cap) buf[0] = '\0';
    if (!rep) return 0;
    mft__cal_put(&sb, "{\n  \"ok\": %s,\n  \"error\": ", rep->msg[0] ? "false" : "true");
    if (rep->msg[0]) mft__cal_put_str(&sb, rep->msg); else mft__cal_put(&sb, "null");
    mft__cal_put(&sb, ",\n  \"control\": \"%s\",\n  \"rms_unit\": ", rep->control ? "displacement" : "force");
    mft__cal_put_str(&sb, rep->rms_unit[0] ? rep->rms_unit : "mm");
    mft__cal_put(&sb, ",\n  \"effects_added\": ");
    mft__cal_put_effects(&sb, rep->effects_added, rep->n_added);
    mft__cal_put(&sb, ",\n  \"model_effects\": ");
    mft__cal_put_effects(&sb, rep->model_effects, rep->n_model);
    mft__cal_put(&sb, ",\n  \"indistinguishable\": [");
    for (i = 0; i < rep->ngroup; ++i) {
        mft__cal_put(&sb, "%s\n    {\"effects\": ", i ? "," : "");
        mft__cal_put_effects(&sb, rep->group[i].effect, rep->group[i].n);
        mft__cal_put(&sb, ", \"experiment\": ");
        mft__cal_put_str(&sb, rep->group[i].experiment);
        mft__cal_put(&sb, "}");
    }
    mft__cal_put(&sb, "%s],\n  \"rank\": %d,\n  \"n_params\": %d,\n  \"not_identified\": ", rep->ngroup ? "\n  " : "",
                 rep->rank, rep->np);
    mft__cal_put_str(&sb, rep->not_identified);
    mft__cal_put(&sb, ",\n  \"f2_bound\": ");
    if (rep->f2_bound) mft__cal_put_num(&sb, rep->f2_bound_value); else mft__cal_put(&sb, "null");
    mft__cal_put(&sb, ",\n  \"model_snaps\": {\"open\": %d, \"close\": %d, \"spinodal_samples\": %d}", rep->n_open_snaps,
                 rep->n_close_snaps, rep->n_spinodal);
    mft__cal_put(&sb, ",\n  \"starts\": %d,\n  \"start_spread\": ", rep->nstart);
    mft__cal_put_num(&sb, rep->start_spread);
    mft__cal_put(&sb, ",\n  \"specimens\": {\"n\": %d, \"names\": [\"k1\", \"k2\", \"k3\", \"l1\", \"l2\"], \"median\": [", rep->spec_n);
    for (i = 0; i < 5; ++i) { mft__cal_put(&sb, "%s", i ? ", " : ""); mft__cal_put_num(&sb, rep->spec_n ? rep->spec_p[i] : HUGE_VAL); }
    mft__cal_put(&sb, "], \"sd\": [");
    for (i = 0; i < 5; ++i) { mft__cal_put(&sb, "%s", i ? ", " : ""); mft__cal_put_num(&sb, rep->spec_n ? rep->spec_sd[i] : HUGE_VAL); }
    mft__cal_put(&sb, "], \"median_sd\": [");
    for (i = 0; i < 5; ++i) { mft__cal_put(&sb, "%s", i ? ", " : ""); mft__cal_put_num(&sb, rep->spec_n ? rep->spec_se[i] : HUGE_VAL); }
    mft__cal_put(&sb, "]}");
    mft__cal_put(&sb, ",\n  \"rms_before\": "); mft__cal_put_num(&sb, rep->rms_before);
    mft__cal_put(&sb, ",\n  \"rms_before_sd\": "); mft__cal_put_num(&sb, rep->rms_before_sd);
    mft__cal_put(&sb, ",\n  \"rms_after\": "); mft__cal_put_num(&sb, rep->rms_after);
    mft__cal_put(&sb, ",\n  \"rms_after_sd\": "); mft__cal_put_num(&sb, rep->rms_after_sd);
    mft__cal_put(&sb, ",\n  \"noise_floor\": "); mft__cal_put_num(&sb, rep->noise_floor);
    mft__cal_put(&sb, ",\n  \"noise_rho\": "); mft__cal_put_num(&sb, rep->noise_rho);
    mft__cal_put(&sb, ",\n  \"noise_declared\": ");
    if (rep->noise_declared >= 0.0) mft__cal_put_num(&sb, rep->noise_declared); else mft__cal_put(&sb, "null");
    mft__cal_put(&sb, ",\n  \"unexplained\": %s", rep->unexplained ? "true" : "false");
    mft__cal_put(&sb, ",\n  \"trend\": {\"found\": %s, \"beat_candidate\": %s, \"channel\": \"%s\", \"rate\": ",
                 rep->trend_found ? "true" : "false", rep->trend_won ? "true" : "false", rep->trend_kind ? "input" : "measured");
    mft__cal_put_num(&sb, rep->trend_rate);
    mft__cal_put(&sb, ", \"statistic\": "); mft__cal_put_num(&sb, rep->trend_stat);
    mft__cal_put(&sb, ", \"share\": "); mft__cal_put_num(&sb, rep->trend_share);
    mft__cal_put(&sb, "}");
    mft__cal_put(&sb, ",\n  \"verdict\": "); mft__cal_put_str(&sb, rep->verdict);
    mft__cal_put(&sb, ",\n  \"indistinguishable_text\": "); mft__cal_put_str(&sb, rep->indistinct);
    mft__cal_put(&sb, ",\n  \"params\": {");
    for (i = 0; i < rep->np; ++i) {
        mft__cal_put(&sb, "%s\n    ", i ? "," : "");
        mft__cal_put_str(&sb, rep->pname[i]);
        mft__cal_put(&sb, ": {\"value\": "); mft__cal_put_num(&sb, rep->pval[i]);
        mft__cal_put(&sb, ", \"sd\": "); mft__cal_put_num(&sb, rep->psd[i]);
        mft__cal_put(&sb, ", \"sd_status\": \"%s\"}", mft__cal_sd_states[rep->pstate[i]]);
    }
    mft__cal_put(&sb, "\n  },\n  \"law\": {\"k\": [");
    for (i = 0; i < rep->law.nseg; ++i) { mft__cal_put(&sb, "%s", i ? ", " : ""); mft__cal_put_num(&sb, rep->law.k[i]); }
    mft__cal_put(&sb, "], \"brk\": [");
    for (i = 0; i + 1 < rep->law.nseg; ++i) { mft__cal_put(&sb, "%s", i ? ", " : ""); mft__cal_put_num(&sb, rep->law.brk[i]); }
    mft__cal_put(&sb, "]},\n  \"s10\": {\"trilinear\": %s, \"units\": %d, \"names\": [\"k1\", \"k2\", \"k3\", \"l1\", \"l2\"], \"value\": [",
                 rep->s10_trilinear ? "true" : "false", rep->s10_units);
    for (i = 0; i < 5; ++i) { mft__cal_put(&sb, "%s", i ? ", " : ""); mft__cal_put_num(&sb, rep->s10_p[i]); }
    mft__cal_put(&sb, "], \"sd\": [");
    for (i = 0; i < 5; ++i) { mft__cal_put(&sb, "%s", i ? ", " : ""); mft__cal_put_num(&sb, rep->s10_sd[i] >= 0 ? rep->s10_sd[i] : HUGE_VAL); }
    mft__cal_put(&sb, "], \"rank\": %d},\n  \"stages\": [", rep->s10_rank);
    for (i = 0; i < rep->nstage; ++i) {
        const mft_cal_stage *s = &rep->stage[i];
        mft__cal_put(&sb, "%s\n    {\"effect\": ", i ? "," : "");
        mft__cal_put_str(&sb, i ? mft_cal_effect_name(s->effect) : "baseline");
        mft__cal_put(&sb, ", \"rms\": "); mft__cal_put_num(&sb, s->rms);
        mft__cal_put(&sb, ", \"rms_sd\": "); mft__cal_put_num(&sb, s->rms_sd);
        mft__cal_put(&sb, ", \"bic\": "); mft__cal_put_num(&sb, s->bic);
        mft__cal_put(&sb, ", \"z\": "); mft__cal_put_num(&sb, s->z);
        mft__cal_put(&sb, ", \"whiteness_p\": "); mft__cal_put_num(&sb, s->white_p);
        mft__cal_put(&sb, "}");
    }
    mft__cal_put(&sb, "\n  ],\n  \"scores\": {");
    for (e = 0; e < MFT_CAL_EFFECT_COUNT; ++e) {
        mft__cal_put(&sb, "%s", e ? ", " : "");
        mft__cal_put_str(&sb, mft_cal_effect_name(e));
        mft__cal_put(&sb, ": ");
        if (rep->applicable[e]) mft__cal_put_num(&sb, rep->score[e]); else mft__cal_put(&sb, "null");
    }
    mft__cal_put(&sb, "}\n}\n");
    return sb.len;
}
#endif /* MFT_NO_CALIBRATION */

#endif /* MFT__IMPLEMENTATION_DONE */
#endif /* MFT_IMPLEMENTATION && !MFT_NO_IMPLEMENTATION */

/*
------------------------------------------------------------------------------
This software is available under the MIT License (also in the file LICENSE).

MIT License

Copyright (c) 2026 the mft.h authors

Permission is hereby granted, free of charge, to any person obtaining a copy
of this software and associated documentation files (the "Software"), to deal
in the Software without restriction, including without limitation the rights
to use, copy, modify, merge, publish, distribute, sublicense, and/or sell
copies of the Software, and to permit persons to whom the Software is
furnished to do so, subject to the following conditions:

The above copyright notice and this permission notice shall be included in all
copies or substantial portions of the Software.

THE SOFTWARE IS PROVIDED "AS IS", WITHOUT WARRANTY OF ANY KIND, EXPRESS OR
IMPLIED, INCLUDING BUT NOT LIMITED TO THE WARRANTIES OF MERCHANTABILITY,
FITNESS FOR A PARTICULAR PURPOSE AND NONINFRINGEMENT. IN NO EVENT SHALL THE
AUTHORS OR COPYRIGHT HOLDERS BE LIABLE FOR ANY CLAIM, DAMAGES OR OTHER
LIABILITY, WHETHER IN AN ACTION OF CONTRACT, TORT OR OTHERWISE, ARISING FROM,
OUT OF OR IN CONNECTION WITH THE SOFTWARE OR THE USE OR OTHER DEALINGS IN THE
SOFTWARE.
------------------------------------------------------------------------------
*/
