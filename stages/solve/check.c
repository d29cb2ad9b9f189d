/* check: the instability detector and the outflow (SPHERA's checks of a step; docs/
 * architecture.md, step 5). check_flags_range() is the branch-free scan the update runs over
 * each chunk it has just written (integrate.c), check_state() names the first bad particle
 * after a step, and check_outflow() removes the particles that left the domain box. They read
 * the state and the domain box only; the run loop (solver.c) calls them after each step. */
#include <float.h>
#include <math.h>
#include <omp.h>
#include <stdint.h>

#include "log.h"
#include "simd.h"
#include "solver.h"

/* What makes particle i unstable, as bits (0: nothing), without branches so that the scan over
 * all particles vectorises: a NaN or infinite position or velocity, a position outside the
 * domain box on a non-periodic axis, a NaN density, a density outside [rho_lo, rho_hi]. */
enum { CHECK_BAD_NAN = 1, CHECK_BAD_BOX = 2, CHECK_BAD_RHO_NAN = 4, CHECK_BAD_RHO = 8 };
static const char *const check_bad_why[] = {"position or velocity is NaN", "left the domain box",
                                          "density is NaN", "density outside the allowed band"};

static inline __attribute__((always_inline)) uint64_t check_axis_flags(double x, double v,
                                                                      double lo, double hi) {
    return (uint64_t)!((fabs(x) <= DBL_MAX) & (fabs(v) <= DBL_MAX)) * CHECK_BAD_NAN |
           (uint64_t)((x < lo) | (x > hi)) * CHECK_BAD_BOX;
}

/* the limits the check applies: the domain box (infinite on periodic axes and, in 2D, on z)
 * and the density band */
typedef struct {
    double lo[3], hi[3], rho_lo, rho_hi;
} check_limits;

static inline __attribute__((always_inline)) uint64_t
check_particle_flags(const check_limits *L, double x, double y, double z, double vx, double vy,
                   double vz, double rho) {
    return check_axis_flags(x, vx, L->lo[0], L->hi[0]) | check_axis_flags(y, vy, L->lo[1], L->hi[1]) |
           check_axis_flags(z, vz, L->lo[2], L->hi[2]) | (uint64_t)(rho != rho) * CHECK_BAD_RHO_NAN |
           (uint64_t)((rho < L->rho_lo) | (rho > L->rho_hi)) * CHECK_BAD_RHO;
}

/* the union of the flags of the particles i0 .. i1 - 1 (a vector loop) */
SPATE_HOT static uint64_t check_flags_any(const check_limits *limits, const double *const x[3],
                                        const double *const v[3], const double *rho, size_t i0,
                                        size_t i1) {
    const check_limits L = *limits;
    const double *x0 = x[0], *x1 = x[1], *x2 = x[2], *v0 = v[0], *v1 = v[1], *v2 = v[2];
    uint64_t any = 0;
#pragma omp simd reduction(| : any)
    for (size_t i = i0; i < i1; i++)
        any |= check_particle_flags(&L, x0[i], x1[i], x2[i], v0[i], v1[i], v2[i], rho[i]);
    return any;
}

/* the check's view of the particles: 3 axes (2D: the first axis again, never out of bounds) */
static void check_view(const solver *s, const double *x[3], const double *v[3],
                           check_limits *L) {
    const cells_grid *g = &s->grid;
    for (int a = 0; a < 3; a++) {
        int on = a < s->par.dim;
        x[a] = s->ps.x[on ? a : 0];
        v[a] = s->ps.v[on ? a : 0];
        L->lo[a] = on && !g->periodic[a] ? g->lo[a] : -INFINITY;
        L->hi[a] = on && !g->periodic[a] ? g->hi[a] : INFINITY;
    }
    L->rho_lo = s->par.rho_min * s->par.rho0;
    L->rho_hi = s->par.rho_max * s->par.rho0;
}

uint64_t check_flags_range(const solver *s, size_t i0, size_t i1) {
    const double *x[3], *v[3];
    check_limits L;
    check_view(s, x, v, &L);
    return check_flags_any(&L, x, v, s->ps.rho, i0, i1);
}

/* The instability detector: NaN, density outside [rho_min, rho_max] rho0, a particle outside
 * the domain box, dt below its floor (unless the step was cut to land on an output time or the
 * end). Names step, time, particle (the lowest id among the bad ones, whatever the thread
 * count) and cause. The scan is the last update's (s->scan_flags)
 * while it holds: nothing changes the state between the two but the outflow, which only
 * removes particles, and only those outside the box. */
int check_state(solver *s) {
    const part_set *ps = &s->ps;
    const cells_grid *g = &s->grid;
    /* a step cut short to land on the next output time or t_end (integrate_dt) may be a sliver
     * (t_end = 0.1000000002 after an output at 0.1): that is no collapse */
    double land = fmin(s->next_out, s->par.t_end);
    int landed = fabs(s->t - land) <= 1e-9 * s->par.t_end;
    if (!landed && !(s->dt >= s->par.dt_min)) {
        log_error("unstable: step %ld, t = %.6g s: time step %.3g s below dt_min %.3g s", s->step,
                  s->t, s->dt, s->par.dt_min);
        return -1;
    }
    size_t n = ps->n;
    const double *x[3], *v[3];
    check_limits L;
    check_view(s, x, v, &L);
    uint64_t any = s->scan_flags;
    if (!s->scan_valid) {
        any = 0;
#pragma omp parallel reduction(| : any)
        {
            size_t i0, i1;
            balance_static_range(n, &i0, &i1);
            any |= check_flags_any(&L, x, v, ps->rho, i0, i1);
        }
    }
    if (any == 0) return 0;
    long bad = -1;
    uint64_t why = 0;
    for (size_t i = 0; i < n; i++) {
        uint64_t f = check_flags_any(&L, x, v, ps->rho, i, i + 1);
        if (f && (bad < 0 || ps->id[i] < ps->id[bad])) {
            bad = (long)i;
            why = f;
        }
    }
    int k = 0;
    while (!(why & (uint64_t)1 << k)) k++; /* the first cause in check_bad_why's order */
    const char *cause = check_bad_why[k];
    size_t i = (size_t)bad;
    log_error("unstable: step %ld, t = %.6g s: particle %d at (%.6g, %.6g, %.6g) v = (%.4g, %.4g, "
              "%.4g) rho = %.6g kg/m3: %s (band %.6g-%.6g rho0, domain [%.4g, %.4g] x [%.4g, %.4g])",
              s->step, s->t, ps->id[i], ps->x[0][i], ps->x[1][i], s->par.dim == 3 ? ps->x[2][i] : 0.0,
              ps->v[0][i], ps->v[1][i], s->par.dim == 3 ? ps->v[2][i] : 0.0, ps->rho[i], cause,
              s->par.rho_min, s->par.rho_max, g->lo[0], g->hi[0], g->lo[1], g->hi[1]);
    return -1;
}

/* outside the domain box on a non-periodic axis, at a finite position (a NaN is left to
 * check_state): the check's box rule and limits (check_axis_flags, check_view) */
static int check_outside(const check_limits *L, const double *const x[3], size_t i) {
    for (int a = 0; a < 3; a++) {
        double xa = x[a][i];
        if (fabs(xa) <= DBL_MAX && (check_axis_flags(xa, 0, L->lo[a], L->hi[a]) & CHECK_BAD_BOX))
            return 1;
    }
    return 0;
}

void check_remove(solver *s, int (*where)(const solver *s, size_t i, const void *arg),
                  const void *arg, long *count, double *volume) {
    part_set *ps = &s->ps;
    size_t n = ps->n, k = 0;
    for (size_t i = 0; i < n; i++) {
        int to = where(s, i, arg);
        if (to >= 0) {
            count[to]++;
            volume[to] += ps->mass[i] / s->par.rho0;
            continue;
        }
        if (k != i) part_move(ps, k, i); /* compact in place, keeping the order */
        k++;
    }
    if (k != n) s->scan_valid = 0; /* the scan saw the particles that left */
    ps->n = k;
}

/* check_remove's rule of the outflow: outside the box (check_outside, its view and limits in
 * arg) goes to count 0 */
typedef struct {
    const double *x[3], *v[3];
    check_limits L;
} check_box_view;

static int check_outflow_where(const solver *s, size_t i, const void *arg) {
    const check_box_view *b = arg;
    (void)s;
    return check_outside(&b->L, b->x, i) ? 0 : -1;
}

void check_outflow(solver *s) {
    if (!s->par.outflow) return;
    check_box_view b;
    check_view(s, b.x, b.v, &b.L);
    check_remove(s, check_outflow_where, &b, &s->stats.outflow_count, &s->stats.outflow_volume);
}
