/* solver: the weakly compressible SPH solver of spate-solve (SPHERA v9, section 2.1 and 5).
 *
 * State lives in a part_set (struct of arrays, kept sorted by background cell); derived per-step
 * arrays (accelerations, density rates, smoothing sums, SA boundary terms) live beside it.
 * One step: sort by cell -> SA boundary terms for particles within 2h of a face -> pair loop(s)
 * -> integrator update -> checks. The pair loop is one source specialised at compile time for
 * dimension, kernel and the terms a pass needs, and cloned per instruction set (interact.c). */
#ifndef SPATE_SOLVER_H
#define SPATE_SOLVER_H

#include <math.h>
#include <omp.h>
#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "boundary.h"
#include "case.h"
#include "grids.h"
#include "kernel.h"
#include "part.h"
#include "physics.h"
#include "sabound.h"
#include "terrain.h"
#include "wall_sa.h"
#include "visibility.h"

/* background grid of cells of side >= R, particles sorted by cell (counting sort) */
typedef struct {
    int dim;
    int n[3];                 /* cells per axis */
    double lo[3], hi[3];      /* grid box (domain) */
    double cs[3];             /* cell side per axis (>= R) */
    double inv_cs[3];         /* 1 / cs */
    int periodic[3];
    int any_periodic;
    size_t ncell;
    uint32_t *start;          /* ncell + 1: particles of cell c are [start[c], start[c+1]) */
    size_t act_lo, act_hi, act_n; /* the last sort's lowest and highest occupied cell, and n */
    long global_sorts;        /* sorts that took the global path (cells_sort; statistics) */
    uint32_t *cell_of;        /* per slot, its particle's cell in the last sort (cells < 2^31:
                                 cells_setup); the local sort compares the new ones with it */
    uint32_t *perm;           /* sort permutation (particle ids are int32 too) */
    /* the sort's per-thread state (cells.c): h, in the global sort thread t's histogram over
     * the cells lo .. hi of its block's particles, in the local sort the record of each chunk
     * of its cells (cells_window); lo .. hi, in the local sort the cells it owns that hold
     * particles now; and the slots its particles move to (cells_moves_apply) */
    struct cells_hist {
        uint32_t *h;
        size_t cap, lo, hi, sum; /* hi < lo: none; sum: the particles of its cells */
        uint32_t *mv, *src;      /* the slots whose particle changes, and where each one's
                                    new particle comes from (cells_moves_apply) */
        size_t mvcap, nmv;
        struct cells_change {     /* the local sort: a particle of the block that changed cell */
            uint32_t slot, from, to;
        } *chg;
        size_t chgcap, nchg;
        uint32_t *arr; /* the local sort: the slots of the particles arriving in its cells */
        size_t arrcap;
        double *buf; /* the local sort: its moved particles' state when its part of the spares
                        is too small for it */
        size_t bufcap;
        struct cells_chunk *rec; /* the local sort: its chunks of cells to be placed (cells.c) */
        size_t reccap, nrec;
    } *hist;
    int nhist;
    /* faces binned by cell: faces within R of cell c are fidx[fstart[c] .. fstart[c+1]) */
    uint32_t *fstart;
    int32_t *fidx;
    uint32_t *fcell; /* the cells that have faces, ascending: fcell[0 .. nfcell) */
    size_t nfcell;
} cells_grid;

/* spare arrays of the sort's gathers: one barrier per SOL_SPARES gathered fields */
enum { SOL_SPARES = 4 };

/* pass flags of the pair loop (interact.c): the terms a pass computes */
enum { SOL_MOMENTUM = 1, SOL_CONTINUITY = 2, SOL_SMOOTHING = 4 };

/* float32 copies of the per-particle factors the pair terms read (same order as the particles),
 * refreshed at the start of every pass; one allocation (block). p/rho^2 and m/rho are formed
 * once per cell when the pair loop copies its candidates (interact.c). */
typedef struct {
    float *v[3];              /* velocity */
    float *ir, *m;            /* 1/rho, mass */
    float *rhod, *p;          /* rho - rho0 (keeps the digits of density differences), p */
    float *block;
} sol_pairdata;

/* Per-particle double arrays besides the state that a module keeps in particle order: the sort
 * moves them with the particles while `live` is set (cells.c). A module registers its arrays
 * at set-up (sol_carry_add) and sets `live` while they hold values (Heun's stage copies during
 * a step); the sort knows nothing else of them. */
enum { SOL_CARRY_MAX = 12 };
typedef struct {
    double **arr[SOL_CARRY_MAX];
    int n, live;
} sol_carry;
static inline void sol_carry_add(sol_carry *c, double **arr) {
    if (c->n < SOL_CARRY_MAX) c->arr[c->n++] = arr;
}

/* Loops balanced by measured time (balance_cuts): per kind of loop (the pair-pass kinds 1 .. 7,
 * the boundary terms, the streaming loops), thread t of nt takes the particles from cut[t] n
 * to cut[t + 1] n. */
enum { BALANCE_WALL = 8, BALANCE_STREAM = 9, BALANCE_N = 10 };
#define SOL_MAX_THREADS 256
/* one thread's busy time and particles in the streaming loops this step (a cache line each) */
typedef struct {
    double tm;
    size_t done;
    char pad[64 - sizeof(double) - sizeof(size_t)];
} balance_slot;
typedef struct {
    double *cut[BALANCE_N];
    int nt;
    balance_slot *stream; /* SOL_MAX_THREADS slots, 64-byte aligned (balance_stream_cut) */
} balance_set;

/* schema of run/checkpoint.h5 (output.c; a boundary method may add its state to it) */
#define SOL_CHECKPOINT_VERSION 2

/* the boundary methods (wall.h): SA-SPH */
enum sol_wall_kind { SOL_WALL_SA = 0, SOL_WALL_N };

/* The parameters of a run, fixed at set-up (sol_setup: from the case file, the particle file
 * and the scene). The step modules read these, never the case struct. */
typedef struct {
    int dim, vert;            /* dimension, vertical axis */
    /* the physics variants (physics.h): the picked row of each word family (NULL for the
     * on/off families) and the pair loop's PH_ bits of the on/off rows that are on; with the
     * parameters the rows own, they are set by phys_setup */
    const phys_variant *pick[PHYS_FAMILIES];
    int ph;
    kern k;                   /* the kernel's constants (its row's init) */
    double h, R, dx, rho0, c0;
    double nu, alpha;         /* Morris's and Monaghan's viscosity (0 = off) */
    double g[3], fb[3];       /* gravity and body force */
    double delta;             /* delta-SPH coefficient (0 = off) */
    double wall_drag;         /* the walls' quadratic drag coefficient C_f (0 = off) */
    double theta_p, theta_u;  /* partial smoothing of pressure and velocity */
    int smoothing;            /* theta_p > 0 or theta_u > 0 */
    int eos;                  /* enum case_eos (its row: pick[PHYS_EOS]) */
    int integrator;           /* enum case_integrator (its row: pick[PHYS_INTEGRATOR]) */
    double cfl, cv;           /* time-step coefficients (eq. 5.2) */
    double t_end;
    double rho_min, rho_max;  /* the instability band (fractions of rho0) */
    double dt_min;
    int outflow;              /* particles leaving the domain box are removed */
} sol_params;

/* A run's statistics (summary.txt, the last log line). */
typedef struct {
    double pairs_total;       /* pair interactions in momentum passes */
    double pstep_total;       /* particle-steps */
    long reflections;         /* particles put back after crossing a face */
    long outflow_count;       /* particles removed by the outflow (left the domain box) */
    double outflow_volume;    /* their volume m/rho0 (m3, per unit depth in 2D) */
    double wall_start;
    double output_wall;       /* wall time spent writing snapshots and checkpoints in the loop */
    double first_step_wall;   /* wall time of this run's first step (page faults, first sort) */
} sol_stats;

/* The solver: its parameters, the state (particles, time, the modules' own state), its
 * statistics and its buffers. */
typedef struct solver {
    case_t cs;                /* the case as read (set-up and outputs only) */
    const char *case_path, *part_path, *bnd_path, *run_dir, *scene_path;
    char *crs_wkt;            /* the study's CRS and local origin (from the particle file), */
    double origin[3];         /* written into every run file */
    sol_params par;
    sol_stats stats;
    /* state */
    part_set ps;
    boundary_set bnd;
    cells_grid grid;
    int wall_kind;            /* the boundary method (enum sol_wall_kind, wall.h) */
    wall_sa_state sa;         /* SA-SPH's state (wall_sa.h) */
    sol_vis vis;              /* the faces seen from both sides, the masked cells (visibility.c) */
    balance_set bal;          /* measured load balance (balance_cuts) */
    double t, dt, dt_prev;
    long step;
    int first_step;           /* leapfrog: v holds v^0, not v^(-1/2) */
    /* the scan of the state as the last update left it (integrate.c): the check's flags of
     * all particles and the largest |v|^2; valid until the outflow removes a particle */
    uint64_t scan_flags;
    double scan_vmax2;
    int scan_valid;
    double next_out, next_ckpt;
    int snap_count;
    double *snap_times;
    double *snap_n;           /* particles in each snapshot (outflow changes the count) */
    size_t n_ids;             /* particle ids are 0 .. n_ids - 1: the initial count, and the
                                 particles the inlets may add (inout_setup); every per-particle
                                 array holds at least n_ids slots, and ps.n <= n_ids */
    struct flood_state *flood; /* terrain studies: the flood grids (flood.c), else NULL */
    struct monitor_state *monitor; /* sections and monitor points (monitors.c), else NULL */
    struct bed_state *bed;    /* Manning's bed roughness (bed.h), else NULL */
    struct inout_state *inout; /* inlets and outlets (inout.c), else NULL */
    struct ground_state *ground; /* terrain studies: particles below the terrain (ground.c) */
    ter_grid *terrain;        /* terrain studies: the scene's terrain (z, the Manning map), read
                                 once by sol_setup for flood.c, monitors.c, bed.c, ground.c */
    /* buffers: per-particle derived arrays (same order as ps) */
    double *a[3];             /* acceleration */
    double *drho;             /* density rate */
    float *sp, *gam;          /* pressure smoothing sum, Shepard sum (with boundary; float32 like */
    float *su[3];             /* the pair sums) and velocity smoothing sum */
    sol_pairdata pd;          /* float32 pair-loop inputs (interact.c) */
    /* Heun's stage copies (integrate.c), carried by the sort while a step holds them */
    double *x0[3], *v0[3], *rho0v, *a0[3], *drho0;
    sol_carry carry;
    /* spare buffers the sort gathers through (cells.c, cells_permute_all, and the scratch of
     * cells_moved_gather): SOL_SPARES for the double arrays, one each for ids and kinds */
    double *alt_f64[SOL_SPARES];
    int32_t *alt_id;
    uint8_t *alt_kind;
    /* the run's controls */
    long max_steps;           /* stop after this many steps (0 = no limit), for tests */
    int threads;
} solver;

/* The cell index of u = (x - lo) / cs on an axis of n cells: below the grid or NaN 0, above it
 * n - 1. No floor() (a libm call on baseline x86-64) and no branch, so that the sort's loop
 * over the particles vectorises. */
static inline int cells_index_clamp(double u, double n) {
    u = u >= 0 ? u : 0;
    u = u < n ? u : n - 1;
    return (int)u;
}

/* cell of coordinate x along axis a (outside the grid, or NaN: its edge cell) */
static inline int cells_axis_index(const cells_grid *g, int a, double x) {
    return cells_index_clamp((x - g->lo[a]) * g->inv_cs[a], g->n[a]);
}

/* solver.c, the top of the solver: set-up (every module's), the run loop (steps, checks,
 * outputs), release. The step modules below never call back into it. */
int sol_setup(solver *s);
int sol_run(solver *s);
void sol_free(solver *s);

/* check.c: the instability detector. check_flags_range() gives the flags of the particles
 * i0 .. i1 - 1 as bits (0: all sound); check_state() fails the step (-1 after log_error naming
 * step, time, particle and cause) on NaN, a density outside [rho_min, rho_max] rho0, a
 * particle outside the domain box, or dt below dt_min. With [domain] outflow = yes,
 * check_outflow() removes the particles outside the domain box on a non-periodic axis (finite
 * positions; NaN is left to check_state), counting them and their volume m/rho0. */
uint64_t check_flags_range(const solver *s, size_t i0, size_t i1);
int check_state(solver *s);
void check_outflow(solver *s);
/* Removes every particle i for which where(s, i, arg) gives k >= 0 (-1 keeps it), compacting the
 * others in place in their order, and adds 1 to count[k] and its m/rho0 to volume[k]; the last
 * update's scan is void once one is removed. */
void check_remove(solver *s, int (*where)(const solver *s, size_t i, const void *arg),
                  const void *arg, long *count, double *volume);

/* cell index of particle i (positions outside the grid clamp to its edge cells) */
static inline size_t cells_cell_of(const cells_grid *g, int dim, double *const x[3], size_t i) {
    size_t c = 0;
    for (int a = dim - 1; a >= 0; a--) c = c * g->n[a] + cells_axis_index(g, a, x[a][i]);
    return c;
}

/* balance.c: measured load balance. balance_threads() is the thread count of balanced loops (at
 * most SOL_MAX_THREADS); balance_cuts() gives the cuts of one kind of loop (NULL when out of
 * memory); after the loop, balance_adjust() moves them by the threads' measured times
 * tm[0 .. nt) and the particles each handled, done[0 .. nt) of n (left as they are if a time is
 * missing: tm[t] = 0). balance_free() frees every cut. */
int balance_threads(void);
void balance_free(balance_set *b);
double *balance_cuts(solver *s, int kind, int nt);
void balance_adjust(double *cut, const double *tm, const size_t *done, size_t n, int nt);
/* The streaming loops of a step (the local sort, the pair-data refresh, the leapfrog's kick,
 * the update) share one measured cut, so that a particle stays on one core through all of
 * them and a slower core (another tenant on its sibling, a smaller core) gets fewer. Before
 * such a loop, balance_stream_cut() gives the cut (NULL when out of memory); inside its parallel
 * region each thread reports its busy time and particles with balance_stream_add() (ignored in a
 * region of other than nt threads); balance_stream_adjust() moves the cut by the step's sums,
 * once per step. */
double *balance_stream_cut(solver *s, int nt);
void balance_stream_add(solver *s, double tm, size_t done);
void balance_stream_adjust(solver *s);
/* A streaming loop with nothing but its blocks to share: fn(s, i0, i1, arg) on every thread's
 * block of the streaming cut, in one parallel region, its busy time reported (balance_stream_add);
 * 0, or -1 when out of memory. */
int balance_stream_for(solver *s, void (*fn)(solver *s, size_t i0, size_t i1, void *arg),
                   void *arg);
/* Cuts with stealing, for the pair passes: thread t claims its own block (balance_cut_range) from
 * the front in shrinking chunks, and once all of it is claimed takes the back half of the
 * unclaimed part of another thread's block, so that no thread idles at the end while another
 * still works (the cuts follow the last steps' times, not this one's). balance_spans_start() sets
 * the blocks before the parallel region; inside it, balance_span_claim() gives the calling thread
 * its next particles i0 .. i1 - 1, or returns 0 when every block is claimed (n < 2^32, as in
 * the sort). Which thread handles a particle never changes its result. */
typedef struct {
    _Alignas(64) _Atomic uint64_t fb; /* the unclaimed part: front | back << 32 */
} balance_span;
void balance_spans_start(balance_span *sp, const double *cut, int nt, size_t n);
int balance_span_claim(balance_span *sp, int nt, size_t *i0, size_t *i1);
/* inside a parallel region: the calling thread's equal share i0 .. i1 - 1 of n particles, the
 * static partition of the step's streaming loops */
static inline void balance_static_range(size_t n, size_t *i0, size_t *i1) {
    size_t t = (size_t)omp_get_thread_num(), T = (size_t)omp_get_num_threads();
    *i0 = n * t / T;
    *i1 = n * (t + 1) / T;
}
/* the first particle of thread t's block of n (t = nt: n) */
static inline size_t balance_cut_bound(const double *cut, int nt, size_t n, int t) {
    return t == 0 ? 0 : t == nt ? n : (size_t)(cut[t] * (double)n);
}
/* inside the loop's parallel region: the calling thread's particles i0 .. i1 - 1 (an equal
 * share if the region got other than nt threads) */
static inline void balance_cut_range(const double *cut, int nt, size_t n, size_t *i0, size_t *i1) {
    int t = omp_get_thread_num();
    if (omp_get_num_threads() != nt) {
        balance_static_range(n, i0, i1);
        return;
    }
    *i0 = balance_cut_bound(cut, nt, n, t);
    *i1 = balance_cut_bound(cut, nt, n, t + 1);
}

/* cells.c */
int cells_setup(solver *s);
int cells_sort(solver *s);
int cells_resume(solver *s, const int32_t *cell, size_t n);
int cells_bin_faces(solver *s);
/* The cells face f is binned to (cells_bin_faces: its box grown by R): lo[a] .. hi[a] on each
 * axis; 0 where the face lies wholly outside the grid (binned nowhere), else 1. */
int cells_face_cells(const solver *s, size_t f, int lo[3], int hi[3]);
void cells_free(cells_grid *g);


/* visibility.c: the pair loop's wall visibility (visibility.h states the rule).
 * vis_alloc() sizes s->vis for the faces and the cells (after cells_bin_faces); vis_begin()
 * starts an evaluation (before the boundary terms note the sides they see); vis_mark_cells()
 * then marks the cells whose face lists hold a face seen from both sides (none: s->vis.non = 0,
 * and the pair loop runs unmasked); vis_cell_faces() gives cell c's two-sided faces relative to
 * its centre xc, at most s->vis.maxlist, and returns their count. */
int vis_alloc(solver *s);
void vis_free(solver *s);
void vis_begin(solver *s);
int vis_mark_cells(solver *s);
int vis_cell_faces(const solver *s, size_t c, const double xc[3], vis_face *out);

/* interact.c: pair loop over all particles with the given pass flags; returns the number of
 * pair interactions, or -1 (out of memory, after log_error). interact() first refreshes the
 * float32 pair data (s->pd) from the state; interact_same_state() reuses it, for a pass whose
 * state differs from the last pass's only where the caller updated s->pd itself. */
double interact(solver *s, int flags);
double interact_same_state(solver *s, int flags);
int interact_alloc(solver *s);
void interact_free(solver *s);

/* integrate.c: integrate_dt() is the time step of eq. 5.2 (shortened to land on the output
 * times); integrate_step() one step of the case's integrator (sort, boundary terms, then the
 * step of its row in physics.c: passes, update, drift), 0 or -1 after log_error;
 * integrate_leapfrog(), integrate_euler() and integrate_heun() are those steps. */
/* integrate_alloc() allocates the integrator's own per-particle arrays (Heun's stage copies)
 * and registers them with the sort (s->carry); 0 or -1. integrate_free() frees them. */
int integrate_alloc(solver *s);
void integrate_free(solver *s);
double integrate_dt(const solver *s);
int integrate_step(solver *s);
int integrate_leapfrog(solver *s);
int integrate_euler(solver *s);
int integrate_heun(solver *s);

/* output.c */
int out_snapshot(solver *s);
int out_checkpoint(solver *s);
int out_restart(solver *s);
int out_write_xdmf(solver *s);
int out_write_boundary_xdmf(solver *s);
int out_clean_run(solver *s);

/* flood.c: flood grids of a terrain study (run/grids.h5). flood_setup lays them over
 * s->terrain (a no-op without one); flood_step updates the grids from the particles after a step
 * and keeps that step's columns until the next (flood_depth_at reads them);
 * flood_write writes run/grids.h5 atomically; flood_restart reloads it up to the checkpoint. */
int flood_setup(solver *s);
void flood_step(solver *s);
/* The depth of the grid column holding local plan position (x, y) after the last flood_step
 * (0 when dry or too few particles reached it; NaN outside the grid, without terrain or grids). */
double flood_depth_at(const solver *s, double x, double y);
int flood_write(solver *s);
int flood_restart(solver *s);
void flood_free(solver *s);

/* ground.c: the fluid particles below the terrain of a terrain study. ground_setup prepares the
 * counts (a no-op without s->terrain; 0 or -1 after log_error); ground_check counts them
 * at a snapshot and warns with the deepest one's place; ground_summary writes the run's totals
 * to f (NULL: a log line when there were any); ground_free releases the state. */
int ground_setup(solver *s);
void ground_check(solver *s);
void ground_summary(const solver *s, FILE *f);
void ground_free(solver *s);

/* monitors.c: flow-rate sections (every crossing, every step) and monitor points of a terrain
 * study, run/monitors.h5 + run/sections.csv + run/monitors.csv. Same life cycle as flood.c;
 * monitor_step runs after each step, before the outflow removes particles. */
int monitor_setup(solver *s);
int monitor_step(solver *s);
int monitor_write(solver *s);
int monitor_restart(solver *s);
void monitor_free(solver *s);

/* inout.c: the inlets and outlets of the case ([inlet:NAME], [outlet:NAME]; no-ops without).
 * inout_setup (after cells_setup, before any per-particle array is allocated) builds the
 * sections, reads the hydrographs, reserves room for the particles the inlets add by t_end and
 * raises n_ids by it; inout_step (after each step's outflow) removes the particles past the
 * outlets, adds the inlets' layers due by s->t and takes a row of run/flow.csv every
 * flow_interval; inout_write writes run/flow.csv atomically; inout_checkpoint adds the state to
 * the checkpoint and inout_restart (after out_restart) reads it back; inout_summary prints the
 * volume balance into summary.txt (f), or logs it (f NULL). The others return 0, or -1 after
 * log_error. */
int inout_setup(solver *s);
void inout_step(solver *s);
int inout_write(solver *s);
int inout_checkpoint(const solver *s, hid_t file);
int inout_restart(solver *s);
void inout_summary(const solver *s, FILE *f);
void inout_free(solver *s);

/* Equation of state: p(rho) and rho(p), linear (eq. 2.8) or Tait's B ((rho/rho0)^7 - 1) with
 * B = c0^2 rho0 / 7. Inline, as they run for every particle every step; the _t forms take the
 * EOS type as an argument (pass a constant for a specialised loop). */
static inline double sol_eos_p_t(const solver *s, double rho, int eos) {
    if (eos == CASE_EOS_TAIT) {
        double B = s->par.c0 * s->par.c0 * s->par.rho0 / 7, r = rho / s->par.rho0;
        double r2 = r * r, r3 = r2 * r;
        return B * (r3 * r3 * r - 1);
    }
    return s->par.c0 * s->par.c0 * (rho - s->par.rho0); /* eq. 2.8 */
}

static inline double sol_eos_rho_t(const solver *s, double p, int eos) {
    if (eos == CASE_EOS_TAIT) {
        double B = s->par.c0 * s->par.c0 * s->par.rho0 / 7, x = 1 + p / B;
        return s->par.rho0 * (x > 0 ? pow(x, 1.0 / 7) : 0);
    }
    return s->par.rho0 + p / (s->par.c0 * s->par.c0);
}

static inline double sol_eos_p(const solver *s, double rho) {
    return sol_eos_p_t(s, rho, s->par.eos);
}

static inline double sol_eos_rho(const solver *s, double p) {
    return sol_eos_rho_t(s, p, s->par.eos);
}

#endif
