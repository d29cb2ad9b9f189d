/* Time integration (SPHERA section 5): Leapfrog (eq. 5.1, default), symplectic Euler and Heun,
 * with dt from eq. 5.2, SPHERA's partial smoothing of pressure and velocity after the update,
 * and the move of the particles (with periodic wrap, and put back if a move crossed a face).
 * Each integrator's step is the step of its row in the physics table (physics.c), with its
 * case-file name and its measured cfl limit. */
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "log.h"
#include "simd.h"
#include "wall.h"

/* the largest |v|^2 of the particles i0 .. i1 - 1 (a NaN is left to the check) */
/* max |v|^2 over particles i0 .. i1 - 1, in a vector loop for a constant dimension */
static inline __attribute__((always_inline)) double integ_vmax2_dim(const solver *s, size_t i0,
                                                                   size_t i1, const int dim) {
    const double *v0 = s->ps.v[0], *v1 = s->ps.v[1], *v2 = s->ps.v[dim == 3 ? 2 : 1];
    double vmax2 = 0;
#pragma omp simd reduction(max : vmax2)
    for (size_t i = i0; i < i1; i++) {
        double q = v0[i] * v0[i] + v1[i] * v1[i];
        if (dim == 3) q += v2[i] * v2[i];
        vmax2 = q > vmax2 ? q : vmax2;
    }
    return vmax2;
}

SPATE_HOT static double integ_vmax2(const solver *s, size_t i0, size_t i1) {
    return s->par.dim == 2 ? integ_vmax2_dim(s, i0, i1, 2) : integ_vmax2_dim(s, i0, i1, 3);
}

/* eq. 5.2: dt = min(Cv 2h^2/nu, CFL 2h/(c + |u|max)), shortened to land on output times; |u|max
 * from the last update's scan while it holds (s->scan_valid) */
double integrate_dt(const solver *s) {
    double vmax2 = s->scan_valid ? s->scan_vmax2 : 0;
    size_t n = s->ps.n;
    if (!s->scan_valid) {
#pragma omp parallel reduction(max : vmax2)
        {
            size_t i0, i1;
            balance_static_range(n, &i0, &i1);
            vmax2 = integ_vmax2(s, i0, i1);
        }
    }
    double dt = s->par.cfl * 2 * s->par.h / (s->par.c0 + sqrt(vmax2));
    if (s->par.nu > 0) dt = fmin(dt, s->par.cv * 2 * s->par.h * s->par.h / s->par.nu);
    /* land exactly on the next output time or the end; never shorten a step below half */
    double next = fmin(s->next_out, s->par.t_end), rem = next - s->t;
    if (rem > 0 && rem < dt) dt = rem;
    else if (rem > 0 && rem < 2 * dt) dt = 0.5 * rem;
    return dt;
}

/* The pressure and smoothing factors of a step (integ_pressure_block). */
typedef struct {
    double dt, fp, fu;
    int dop, dou, add_drho;
} integ_update;

static integ_update integ_update_of(const solver *s, double dt, int have_sums, int add_drho) {
    integ_update u = {dt, fmin(1.0, s->par.theta_p * s->par.c0 * dt / s->par.h),
                      fmin(1.0, s->par.theta_u * s->par.c0 * dt / s->par.h), 0, 0, add_drho};
    u.dop = have_sums && u.fp > 0;
    u.dou = have_sums && u.fu > 0;
    return u;
}

/* Particles i0 .. i1 - 1: rho += dt drho/dt first when add_drho (the leapfrog's density
 * update); p from the EOS, then the partial smoothing of pressure and velocity (Di Monaco et al.
 * 2011): p += theta_p (c dt/h) dp with dp = S/Gamma inside the fluid and S + (0 - p)(1 - Gamma)
 * near the free surface (Gamma < 0.95), rho back from the EOS; v += theta_u (c dt/h) S_u.
 * A vector loop for a constant dimension and EOS (integ_pressure picks them): the choices are
 * selects and every store is unconditional, so the loop has no branch. */
static inline __attribute__((always_inline)) void
integ_pressure_block(solver *s, const integ_update *u, size_t i0, size_t i1, const int dim,
                     const int eos) {
    double *rho = s->ps.rho, *p = s->ps.p;
    double *v0 = s->ps.v[0], *v1 = s->ps.v[1], *v2 = s->ps.v[dim == 3 ? 2 : 1];
    const float *gam = s->gam, *sp = s->sp;
    const float *su0 = s->su[0], *su1 = s->su[1], *su2 = s->su[dim == 3 ? 2 : 1];
    const double *drho = s->drho;
    const double dt = u->dt, fp = u->fp, fu = u->fu;
    const int add = u->add_drho, dop = u->dop, dou = u->dou;
#pragma omp simd
    for (size_t i = i0; i < i1; i++) {
        double r = add ? rho[i] + dt * drho[i] : rho[i];
        double p0 = sol_eos_p_t(s, r, eos), gm = gam[i];
        double dp = gm >= 0.95 ? sp[i] / gm : sp[i] - p0 * (1 - gm);
        double ps = p0 + fp * dp;
        rho[i] = dop ? sol_eos_rho_t(s, ps, eos) : r;
        p[i] = dop ? ps : p0;
        v0[i] = dou ? v0[i] + fu * su0[i] : v0[i];
        v1[i] = dou ? v1[i] + fu * su1[i] : v1[i];
        if (dim == 3) v2[i] = dou ? v2[i] + fu * su2[i] : v2[i];
    }
}

SPATE_HOT static void integ_pressure(solver *s, const integ_update *u, size_t i0, size_t i1) {
    int tait = s->par.eos == CASE_EOS_TAIT;
    if (s->par.dim == 2) {
        if (tait) integ_pressure_block(s, u, i0, i1, 2, CASE_EOS_TAIT);
        else integ_pressure_block(s, u, i0, i1, 2, CASE_EOS_LINEAR);
    } else {
        if (tait) integ_pressure_block(s, u, i0, i1, 3, CASE_EOS_TAIT);
        else integ_pressure_block(s, u, i0, i1, 3, CASE_EOS_LINEAR);
    }
}

/* Particle i, near a frontier: x = xfrom + vel dt, put back by the boundary method when the
 * move crossed a frontier (wall_move; terms_here: this step's terms were computed at xfrom),
 * then wrapped over a periodic edge. Returns the number of reflections. */
static inline __attribute__((always_inline)) long
integ_drift_one(solver *s, const double *const *xfrom, const double *const *vel, double dt,
                int terms_here, size_t i) {
    const cells_grid *g = &s->grid;
    double a[3] = {0, 0, 0}, b[3] = {0, 0, 0};
    for (int d = 0; d < s->par.dim; d++) {
        a[d] = xfrom[d][i];
        b[d] = a[d] + vel[d][i] * dt;
    }
    long refl = wall_move(s, i, xfrom, a, b, terms_here);
    for (int d = 0; d < s->par.dim; d++) {
        if (g->periodic[d]) {
            double L = g->hi[d] - g->lo[d];
            if (b[d] < g->lo[d]) b[d] += L;
            else if (b[d] >= g->hi[d]) b[d] -= L;
        }
        s->ps.x[d][i] = b[d];
    }
    return refl;
}

/* Particles i0 .. i1 - 1 with no frontier within R (wall_near): x = xfrom + vel dt with the
 * periodic wrap, as integ_drift_one moves them, in a vector loop per axis (a constant
 * dimension); the others keep x = xfrom here, for integ_drift_one. */
static inline __attribute__((always_inline)) void
integ_drift_free_block(solver *s, const double *const *xfrom, const double *const *vel,
                       double dt, size_t i0, size_t i1, const int dim) {
    const cells_grid *g = &s->grid;
    for (int d = 0; d < dim; d++) {
        const double *a = xfrom[d], *v = vel[d];
        double *x = s->ps.x[d];
        const int per = g->periodic[d];
        const double lo = g->lo[d], hi = g->hi[d], L = hi - lo;
#pragma omp simd
        for (size_t i = i0; i < i1; i++) {
            double b = a[i] + v[i] * dt;
            double w = b < lo ? b + L : b >= hi ? b - L : b;
            b = per ? w : b;
            x[i] = wall_near(s, i) ? a[i] : b;
        }
    }
}

SPATE_HOT static void integ_drift_free(solver *s, const double *const *xfrom,
                                       const double *const *vel, double dt, size_t i0,
                                       size_t i1) {
    if (s->par.dim == 2) integ_drift_free_block(s, xfrom, vel, dt, i0, i1, 2);
    else integ_drift_free_block(s, xfrom, vel, dt, i0, i1, 3);
}

/* The drift of particles i0 .. i1 - 1: those with no face within R in the vector loop, then
 * those with boundary terms (a face within R) by integ_drift_one.
 * Returns the number of reflections. */
static long integ_drift_range(solver *s, const double *const *xfrom, const double *const *vel,
                              double dt, int terms_here, size_t i0, size_t i1) {
    long refl = 0;
    integ_drift_free(s, xfrom, vel, dt, i0, i1);
    for (size_t i = i0; i < i1; i++)
        if (wall_near(s, i)) refl += integ_drift_one(s, xfrom, vel, dt, terms_here, i);
    return refl;
}

/* The end of every integrator's step, in one parallel region: each thread's block of particles
 * gets the pressure update and smoothing (integ_pressure_block, a vector loop), the drift from
 * xfrom with the velocity vel (integ_drift_range), and the scan of the new state that the check
 * and the next step's dt read (check_state, integrate_dt: s->scan_*). Each touches only its own
 * particle, so no barrier is needed between them; they go in chunks of INTEG_CHUNK particles, so
 * that a chunk's arrays are still in the core's cache for the next part. The blocks are those of
 * the streaming cut (balance_stream_cut). Returns 0 or -1 when out of memory (after log_error). */
enum { INTEG_CHUNK = 2048 };
static int integ_update_and_drift(solver *s, double dt, int have_sums, int add_drho,
                                   const double *const *xfrom, const double *const *vel,
                                   int terms_here) {
    size_t n = s->ps.n;
    const integ_update u = integ_update_of(s, dt, have_sums, add_drho);
    long refl = 0;
    uint64_t flags = 0;
    double vmax2 = 0;
    const int nt = balance_threads();
    const double *cut = balance_stream_cut(s, nt);
    if (!cut) {
        log_error("out of memory balancing the update of %zu particles", n);
        return -1;
    }
#pragma omp parallel num_threads(nt) reduction(+ : refl) reduction(| : flags) reduction(max : vmax2)
    {
        double w0 = omp_get_wtime();
        size_t i0, i1;
        balance_cut_range(cut, nt, n, &i0, &i1);
        for (size_t a = i0; a < i1; a += INTEG_CHUNK) {
            size_t b = i1 - a > INTEG_CHUNK ? a + INTEG_CHUNK : i1;
            integ_pressure(s, &u, a, b);
            refl += integ_drift_range(s, xfrom, vel, dt, terms_here, a, b);
            flags |= check_flags_range(s, a, b);
            double m = integ_vmax2(s, a, b);
            vmax2 = m > vmax2 ? m : vmax2;
        }
        balance_stream_add(s, omp_get_wtime() - w0, i1 - i0);
    }
    s->stats.reflections += refl;
    s->scan_flags = flags;
    s->scan_vmax2 = vmax2;
    s->scan_valid = 1;
    return 0;
}

/* the drift alone (Heun's predictor) */
static void integ_drift(solver *s, const double *const *xfrom, const double *const *vel,
                        double dt, int terms_here) {
    size_t n = s->ps.n;
    long refl = 0;
#pragma omp parallel reduction(+ : refl)
    {
        size_t i0, i1;
        balance_static_range(n, &i0, &i1);
        refl += integ_drift_range(s, xfrom, vel, dt, terms_here, i0, i1);
    }
    s->stats.reflections += refl;
}

static void integ_copy(double **dst, double *const *src, int dim, size_t n) {
    for (int d = 0; d < dim; d++) memcpy(dst[d], src[d], n * sizeof(double));
}

/* v^(n+1/2) = v^(n-1/2) + kick a^n for particles i0 .. i1 - 1 (*arg: kick), and the next
 * pass's pair data of v (only v changes in between); a streaming loop, balance_stream_for */
SPATE_HOT static void integ_kick_range(solver *s, size_t i0, size_t i1, void *arg) {
    const double kick = *(const double *)arg;
    for (int a = 0; a < s->par.dim; a++) {
        double *v = s->ps.v[a];
        const double *acc = s->a[a];
        float *vf = s->pd.v[a];
#pragma omp simd
        for (size_t i = i0; i < i1; i++) {
            v[i] += kick * acc[i];
            vf[i] = (float)v[i];
        }
    }
}

int integrate_leapfrog(solver *s) {
    double np = interact(s, SOL_MOMENTUM);
    if (np < 0) return -1;
    s->stats.pairs_total += np;
    double dt = integrate_dt(s);
    /* v^(n+1/2) = v^(n-1/2) + a^n dt (the first step starts from v^0 with half a step) */
    double kick = s->first_step ? 0.5 * dt : 0.5 * (s->dt_prev + dt);
    if (balance_stream_for(s, integ_kick_range, &kick)) {
        log_error("out of memory balancing the kick of %zu particles", s->ps.n);
        return -1;
    }
    /* rho^(n+1) = rho^n + drho/dt(x^n, v^(n+1/2)) dt, smoothing sums with the same state */
    int sm = s->par.smoothing;
    if (interact_same_state(s, SOL_CONTINUITY | (sm ? SOL_SMOOTHING : 0)) < 0) return -1;
    if (integ_update_and_drift(s, dt, sm, 1, (const double *const *)s->ps.x,
                               (const double *const *)s->ps.v, 1))
        return -1;
    s->dt = dt;
    return 0;
}

int integrate_euler(solver *s) {
    size_t n = s->ps.n;
    int sm = s->par.smoothing;
    double np = interact(s, SOL_MOMENTUM | SOL_CONTINUITY | (sm ? SOL_SMOOTHING : 0));
    if (np < 0) return -1;
    s->stats.pairs_total += np;
    double dt = integrate_dt(s);
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < n; i++) {
        for (int a = 0; a < s->par.dim; a++) s->ps.v[a][i] += dt * s->a[a][i];
        s->ps.rho[i] += dt * s->drho[i];
    }
    if (integ_update_and_drift(s, dt, sm, 0, (const double *const *)s->ps.x,
                               (const double *const *)s->ps.v, 1))
        return -1;
    s->dt = dt;
    return 0;
}

/* Heun (explicit trapezoidal): predictor with the derivatives at t^n, corrector with the mean
 * of the derivatives at t^n and at the predicted state. */
int integrate_heun(solver *s) {
    size_t n = s->ps.n;
    int dim = s->par.dim, sm = s->par.smoothing;
    double np = interact(s, SOL_MOMENTUM | SOL_CONTINUITY);
    if (np < 0) return -1;
    s->stats.pairs_total += np;
    double dt = integrate_dt(s);
    s->carry.live = 1;
    integ_copy(s->x0, s->ps.x, dim, n);
    integ_copy(s->v0, s->ps.v, dim, n);
    integ_copy(s->a0, s->a, dim, n);
    memcpy(s->rho0v, s->ps.rho, n * sizeof(double));
    memcpy(s->drho0, s->drho, n * sizeof(double));
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < n; i++) {
        for (int a = 0; a < dim; a++) s->ps.v[a][i] = s->v0[a][i] + dt * s->a0[a][i];
        s->ps.rho[i] = s->rho0v[i] + dt * s->drho0[i];
        s->ps.p[i] = sol_eos_p(s, s->ps.rho[i]);
    }
    integ_drift(s, (const double *const *)s->x0, (const double *const *)s->v0, dt,
                1);
    if (cells_sort(s) || wall_of(s)->update(s)) return -1;
    np = interact(s, SOL_MOMENTUM | SOL_CONTINUITY | (sm ? SOL_SMOOTHING : 0));
    if (np < 0) return -1;
    s->stats.pairs_total += np;
    /* corrector from the stage-1 state; x moves with the mean velocity */
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < n; i++) {
        for (int a = 0; a < dim; a++) {
            double vp = s->ps.v[a][i];
            s->ps.v[a][i] = s->v0[a][i] + 0.5 * dt * (s->a0[a][i] + s->a[a][i]);
            s->a[a][i] = 0.5 * (s->v0[a][i] + vp); /* mean velocity, reused as scratch */
        }
        s->ps.rho[i] = s->rho0v[i] + 0.5 * dt * (s->drho0[i] + s->drho[i]);
    }
    /* the terms are the predicted state's, not those at x0 */
    if (integ_update_and_drift(s, dt, sm, 0, (const double *const *)s->x0,
                               (const double *const *)s->a, 0))
        return -1;
    s->carry.live = 0;
    s->dt = dt;
    return 0;
}

/* Heun's stage copies: x0, v0, a0 per axis, rho0v, drho0, carried by the sort during a step
 * (the order the sort moves them in) */
int integrate_alloc(solver *s) {
    if (s->par.integrator != CASE_INT_HEUN) return 0;
    size_t n = s->ps.cap + 1;
    for (int a = 0; a < s->par.dim; a++) {
        double **arr[3] = {&s->x0[a], &s->v0[a], &s->a0[a]};
        for (int k = 0; k < 3; k++) {
            if (!(*arr[k] = calloc(n, sizeof(double)))) return -1;
            sol_carry_add(&s->carry, arr[k]);
        }
    }
    double **arr[2] = {&s->rho0v, &s->drho0};
    for (int k = 0; k < 2; k++) {
        if (!(*arr[k] = calloc(n, sizeof(double)))) return -1;
        sol_carry_add(&s->carry, arr[k]);
    }
    return 0;
}

void integrate_free(solver *s) {
    for (int a = 0; a < 3; a++) {
        free(s->x0[a]);
        free(s->v0[a]);
        free(s->a0[a]);
    }
    free(s->rho0v);
    free(s->drho0);
}

int integrate_step(solver *s) {
    if (cells_sort(s) || wall_of(s)->update(s)) return -1;
    int rc = s->par.pick[PHYS_INTEGRATOR]->step(s); /* its row in physics.c */
    if (rc) return rc;
    balance_stream_adjust(s);
    s->first_step = 0;
    s->dt_prev = s->dt;
    return 0;
}
