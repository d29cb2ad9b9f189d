/* Solver set-up, the run loop with outputs and checkpoints, and the instability detector. */
#include <errno.h>
#include <float.h>
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "log.h"
#include "simd.h"
#include "wall.h"

static double *sol_alloc_f64(size_t n) { return calloc(n + 1, sizeof(double)); }

static int sol_alloc_arrays(solver *s) {
    size_t n = s->ps.n;
    int heun = s->cs.integrator == CASE_INT_HEUN;
    for (int a = 0; a < s->dim; a++) {
        s->a[a] = sol_alloc_f64(n);
        s->su[a] = calloc(n + 1, sizeof(float));
        if (!s->a[a] || !s->su[a]) return -1;
        if (heun) {
            s->x0[a] = sol_alloc_f64(n);
            s->v0[a] = sol_alloc_f64(n);
            s->a0[a] = sol_alloc_f64(n);
            if (!s->x0[a] || !s->v0[a] || !s->a0[a]) return -1;
        }
    }
    s->drho = sol_alloc_f64(n);
    s->sp = calloc(n + 1, sizeof(float));
    s->gam = calloc(n + 1, sizeof(float));
    if (!s->drho || !s->sp || !s->gam) return -1;
    if (heun) {
        s->rho0v = sol_alloc_f64(n);
        s->drho0 = sol_alloc_f64(n);
        if (!s->rho0v || !s->drho0) return -1;
    }
    return 0;
}

static int sol_mkdir(const char *dir) {
    if (mkdir(dir, 0777) && errno != EEXIST) {
        log_error("%s: cannot create the run directory: %s", dir, strerror(errno));
        return -1;
    }
    return 0;
}

/* The study's CRS (WKT, "" for a lab case) and local origin, from the particle file's root
 * attributes into s->crs_wkt and s->origin; 0, or -1 after log_error. */
static int sol_read_georef(solver *s, hid_t pf) {
    if (h5f_attr_get_str(pf, ".", "crs_wkt", &s->crs_wkt) ||
        h5f_attr_get_f64(pf, ".", "origin", s->origin, 3)) {
        log_error("%s: cannot read the study's crs_wkt and origin attributes", s->part_path);
        return -1;
    }
    return 0;
}

int sol_setup(solver *s) {
    if (case_load(s->case_path, &s->cs)) return -1;
    const case_t *c = &s->cs;
    if (part_read_file(s->part_path, &s->ps)) return -1;
    if (bnd_read_file(s->bnd_path, &s->bnd)) return -1;
    if (s->ps.dim != c->dim || s->bnd.dim != c->dim) {
        log_error("%s: dim %d, but %s has dim %d and %s dim %d", s->case_path, c->dim,
                  s->part_path, s->ps.dim, s->bnd_path, s->bnd.dim);
        return -1;
    }
    if (s->ps.n == 0) {
        log_error("%s: no particles", s->part_path);
        return -1;
    }
    s->dim = c->dim;
    s->vert = case_vertical(c);
    s->dx = c->dx;
    s->h = c->h_over_dx * c->dx;
    s->R = 2 * s->h;
    s->rho0 = c->rho0;
    s->nu = c->nu;
    s->alpha = c->alpha;
    /* a terrain study's particle file names its deepest water column, for c0 = auto; its CRS
     * and local origin pass on to every run file */
    hid_t pf = h5f_open(s->part_path, "particles", PART_SCHEMA_VERSION);
    if (pf < 0 || sol_read_georef(s, pf)) {
        if (pf >= 0) h5f_close(pf);
        return -1;
    }
    if (pf >= 0 && h5f_exists(pf, "particles") > 0 &&
        H5Aexists_by_name(pf, "particles", "water_column", H5P_DEFAULT) > 0)
        h5f_attr_get_f64(pf, "particles", "water_column", &s->cs.water_column, 1);
    if (pf >= 0) h5f_close(pf);
    s->c0 = case_sound_speed(c);
    if (!(s->c0 > 0)) return -1;
    for (int a = 0; a < 3; a++) {
        s->g[a] = a < s->dim ? c->gravity[a] : 0;
        s->fb[a] = a < s->dim ? c->body_force[a] : 0;
    }
    kern_init(&s->k, c->kernel == CASE_KERNEL_WENDLAND ? KERN_WENDLAND : KERN_CUBIC, s->dim, s->h);
    integrate_check(s);
    s->n_ids = s->ps.n;
    if (grid_setup(s) || grid_bin_faces(s)) return -1;
    s->wall_kind = c->boundary; /* enum case_boundary follows wall_methods[] */
    if (wall_of(s)->setup(s)) return -1;
    if (sol_alloc_arrays(s) || interact_alloc(s)) {
        log_error("out of memory for %zu particles", s->ps.n);
        return -1;
    }
    s->t = 0;
    s->step = 0;
    s->first_step = 1;
    s->next_out = c->output_interval;
    s->next_ckpt = c->checkpoint_interval;
    if (sol_mkdir(s->run_dir)) return -1;
    const char *scene = s->scene_path ? s->scene_path : "scene.h5";
    if (flood_setup(s, scene) || monitor_setup(s, scene)) return -1;
    log_info("%zu particles, %zu faces, dx %.4g m, h %.4g m, c0 %.4g m/s, %s kernel, %s", s->ps.n,
             s->bnd.nf, s->dx, s->h, s->c0, s->k.type == KERN_CUBIC ? "cubic" : "Wendland",
             integrate_name(s));
    return 0;
}

void sol_free(solver *s) {
    for (int a = 0; a < 3; a++) {
        free(s->a[a]);
        free(s->su[a]);
        free(s->x0[a]);
        free(s->v0[a]);
        free(s->a0[a]);
    }
    free(s->drho);
    free(s->sp);
    free(s->gam);
    wall_of(s)->release(s);
    free(s->rho0v);
    free(s->drho0);
    for (int k = 0; k < SOL_SPARES; k++) free(s->alt_f64[k]);
    free(s->alt_id);
    free(s->alt_kind);
    free(s->crs_wkt);
    free(s->snap_times);
    free(s->snap_n);
    flood_free(s);
    monitor_free(s);
    interact_free(s);
    sol_balance_free(&s->bal);
    grid_free(&s->grid);
    part_free(&s->ps);
    bnd_free(&s->bnd);
}

/* What makes particle i unstable, as bits (0: nothing), without branches so that the scan over
 * all particles vectorises: a NaN or infinite position or velocity, a position outside the
 * domain box on a non-periodic axis, a NaN density, a density outside [rho_lo, rho_hi]. */
enum { SOL_BAD_NAN = 1, SOL_BAD_BOX = 2, SOL_BAD_RHO_NAN = 4, SOL_BAD_RHO = 8 };
static const char *const sol_bad_why[] = {"position or velocity is NaN", "left the domain box",
                                          "density is NaN", "density outside the allowed band"};

static inline __attribute__((always_inline)) uint64_t sol_axis_flags(double x, double v,
                                                                      double lo, double hi) {
    return (uint64_t)!((fabs(x) <= DBL_MAX) & (fabs(v) <= DBL_MAX)) * SOL_BAD_NAN |
           (uint64_t)((x < lo) | (x > hi)) * SOL_BAD_BOX;
}

/* the limits the check applies: the domain box (infinite on periodic axes and, in 2D, on z)
 * and the density band */
typedef struct {
    double lo[3], hi[3], rho_lo, rho_hi;
} sol_limits;

static inline __attribute__((always_inline)) uint64_t
sol_particle_flags(const sol_limits *L, double x, double y, double z, double vx, double vy,
                   double vz, double rho) {
    return sol_axis_flags(x, vx, L->lo[0], L->hi[0]) | sol_axis_flags(y, vy, L->lo[1], L->hi[1]) |
           sol_axis_flags(z, vz, L->lo[2], L->hi[2]) | (uint64_t)(rho != rho) * SOL_BAD_RHO_NAN |
           (uint64_t)((rho < L->rho_lo) | (rho > L->rho_hi)) * SOL_BAD_RHO;
}

/* the union of the flags of the particles i0 .. i1 - 1 (a vector loop) */
SPATE_HOT static uint64_t sol_flags_any(const sol_limits *limits, const double *const x[3],
                                        const double *const v[3], const double *rho, size_t i0,
                                        size_t i1) {
    const sol_limits L = *limits;
    const double *x0 = x[0], *x1 = x[1], *x2 = x[2], *v0 = v[0], *v1 = v[1], *v2 = v[2];
    uint64_t any = 0;
#pragma omp simd reduction(| : any)
    for (size_t i = i0; i < i1; i++)
        any |= sol_particle_flags(&L, x0[i], x1[i], x2[i], v0[i], v1[i], v2[i], rho[i]);
    return any;
}

/* the check's view of the particles: 3 axes (2D: the first axis again, never out of bounds) */
static void sol_check_view(const solver *s, const double *x[3], const double *v[3],
                           sol_limits *L) {
    const sol_grid *g = &s->grid;
    for (int a = 0; a < 3; a++) {
        int on = a < s->dim;
        x[a] = s->ps.x[on ? a : 0];
        v[a] = s->ps.v[on ? a : 0];
        L->lo[a] = on && !g->periodic[a] ? g->lo[a] : -INFINITY;
        L->hi[a] = on && !g->periodic[a] ? g->hi[a] : INFINITY;
    }
    L->rho_lo = s->cs.rho_min * s->rho0;
    L->rho_hi = s->cs.rho_max * s->rho0;
}

uint64_t sol_flags_range(const solver *s, size_t i0, size_t i1) {
    const double *x[3], *v[3];
    sol_limits L;
    sol_check_view(s, x, v, &L);
    return sol_flags_any(&L, x, v, s->ps.rho, i0, i1);
}

/* The instability detector: NaN, density outside [rho_min, rho_max] rho0, a particle outside
 * the domain box, dt below its floor. Names step, time, particle (the lowest id among the bad
 * ones, whatever the thread count) and cause. The scan is the last update's (s->scan_flags)
 * while it holds: nothing changes the state between the two but the outflow, which only
 * removes particles, and only those outside the box. */
int sol_check(solver *s) {
    const part_set *ps = &s->ps;
    const sol_grid *g = &s->grid;
    if (!(s->dt >= s->cs.dt_min)) {
        log_error("unstable: step %ld, t = %.6g s: time step %.3g s below dt_min %.3g s", s->step,
                  s->t, s->dt, s->cs.dt_min);
        return -1;
    }
    size_t n = ps->n;
    const double *x[3], *v[3];
    sol_limits L;
    sol_check_view(s, x, v, &L);
    uint64_t any = s->scan_flags;
    if (!s->scan_valid) {
        any = 0;
#pragma omp parallel reduction(| : any)
        {
            size_t i0, i1;
            sol_static_range(n, &i0, &i1);
            any |= sol_flags_any(&L, x, v, ps->rho, i0, i1);
        }
    }
    if (any == 0) return 0;
    long bad = -1;
    uint64_t why = 0;
    for (size_t i = 0; i < n; i++) {
        uint64_t f = sol_flags_any(&L, x, v, ps->rho, i, i + 1);
        if (f && (bad < 0 || ps->id[i] < ps->id[bad])) {
            bad = (long)i;
            why = f;
        }
    }
    int k = 0;
    while (!(why & (uint64_t)1 << k)) k++; /* the first cause in sol_bad_why's order */
    const char *cause = sol_bad_why[k];
    size_t i = (size_t)bad;
    log_error("unstable: step %ld, t = %.6g s: particle %d at (%.6g, %.6g, %.6g) v = (%.4g, %.4g, "
              "%.4g) rho = %.6g kg/m3: %s (band %.6g-%.6g rho0, domain [%.4g, %.4g] x [%.4g, %.4g])",
              s->step, s->t, ps->id[i], ps->x[0][i], ps->x[1][i], s->dim == 3 ? ps->x[2][i] : 0.0,
              ps->v[0][i], ps->v[1][i], s->dim == 3 ? ps->v[2][i] : 0.0, ps->rho[i], cause,
              s->cs.rho_min, s->cs.rho_max, g->lo[0], g->hi[0], g->lo[1], g->hi[1]);
    return -1;
}

/* outside the domain box on a non-periodic axis, at a finite position (a NaN is left to
 * sol_check): the check's box rule and limits (sol_axis_flags, sol_check_view) */
static int sol_outside(const sol_limits *L, const double *const x[3], size_t i) {
    for (int a = 0; a < 3; a++) {
        double xa = x[a][i];
        if (fabs(xa) <= DBL_MAX && (sol_axis_flags(xa, 0, L->lo[a], L->hi[a]) & SOL_BAD_BOX))
            return 1;
    }
    return 0;
}

void sol_outflow(solver *s) {
    if (!s->cs.outflow) return;
    part_set *ps = &s->ps;
    size_t n = ps->n, k = 0;
    const double *x[3], *v[3];
    sol_limits L;
    sol_check_view(s, x, v, &L);
    for (size_t i = 0; i < n; i++) {
        if (sol_outside(&L, x, i)) {
            s->outflow_count++;
            s->outflow_volume += ps->mass[i] / s->rho0;
            continue;
        }
        if (k != i) part_move(ps, k, i); /* compact in place, keeping the order */
        k++;
    }
    if (k != n) s->scan_valid = 0; /* the scan saw the particles that left */
    ps->n = k;
}

/* the run's totals; the rates are this run's (after --restart, the steps since the restart over
 * this run's wall time) */
static void sol_summary(solver *s, double wall, double psteps) {
    double rate = wall > 0 ? psteps / wall : 0, prate = wall > 0 ? s->pairs_total / wall : 0;
    char wstats[128];
    wall_of(s)->stats(s, wstats, sizeof wstats);
    log_info("done: %ld steps, %zu particles, t = %.6g s, wall %.3f s, %.4g particle-steps/s, "
             "%.4g pair interactions/s, %s, %ld wall reflections, %ld evaluations masked "
             "behind thin walls",
             s->step, s->ps.n, s->t, wall, rate, prate, wstats, s->reflections, s->vis.masked);
    if (s->cs.outflow)
        log_info("outflow: %ld particles, %.6g m3 left the domain", s->outflow_count,
                 s->outflow_volume);
    char path[1100];
    snprintf(path, sizeof path, "%s/summary.txt", s->run_dir);
    FILE *f = fopen(path, "w");
    if (!f) return;
    fprintf(f, "steps = %ld\nparticles = %zu\nt = %.9g\nwall_s = %.6f\nparticle_steps_per_s = %.6g\n"
               "pair_interactions_per_s = %.6g\nthreads = %d\nreflections = %ld\n"
               "outflow_particles = %ld\noutflow_volume_m3 = %.9g\noutput_wall_s = %.6f\n"
               "first_step_wall_s = %.6f\nmasked_evaluations = %ld\n",
            s->step, s->ps.n, s->t, wall, rate, prate, s->threads, s->reflections,
            s->outflow_count, s->outflow_volume, s->output_wall, s->first_step_wall,
            s->vis.masked);
    fclose(f);
}

/* The outputs of the time loop, timed (summary.txt's output_wall_s). Snapshots and checkpoints
 * are deflated at [run] snapshot_deflate (default 0: zlib at any level took ~18 ms per MB here,
 * 8 % of a 2D dam break writing every 0.01 s, for files half the size); the small flood grids
 * and monitors keep h5f's default level. */
static int sol_snapshot(solver *s) {
    double w = log_wall();
    h5f_set_deflate(s->cs.snapshot_deflate);
    int rc = out_snapshot(s);
    h5f_set_deflate(H5F_DEFLATE_DEFAULT);
    s->output_wall += log_wall() - w;
    return rc;
}

static int sol_checkpoint(solver *s) {
    double w = log_wall();
    h5f_set_deflate(s->cs.snapshot_deflate);
    int rc = out_checkpoint(s);
    h5f_set_deflate(H5F_DEFLATE_DEFAULT);
    rc = rc || flood_write(s) || monitor_write(s);
    s->output_wall += log_wall() - w;
    return rc;
}

int sol_run(solver *s) {
    const case_t *c = &s->cs;
    double t_end = c->t_end, eps = 1e-9 * t_end;
    if (s->step == 0 && s->snap_count == 0 && sol_snapshot(s)) return -1;
    log_progress pr;
    log_progress_start(&pr, s->t, t_end);
    double w0 = log_wall(), ps0 = s->pstep_total;
    s->output_wall = 0; /* the loop's outputs only: not the snapshot of the state at rest above */
    long steps_run = 0;
    while (s->t < t_end - eps) {
        if (integrate_step(s)) {
            log_progress_end(&pr);
            return -1;
        }
        s->step++;
        steps_run++;
        s->t += s->dt;
        s->pstep_total += (double)s->ps.n;
        flood_step(s); /* before the outflow: water leaving this step still counts */
        if (monitor_step(s)) {
            log_progress_end(&pr);
            return -1;
        }
        sol_outflow(s);
        if (s->ps.n == 0) {
            log_progress_end(&pr);
            log_info("every particle has left the domain at t = %.6g s", s->t);
            break;
        }
        if (sol_check(s)) {
            log_progress_end(&pr);
            char ck[1100];
            snprintf(ck, sizeof ck, "%s/checkpoint.h5", s->run_dir);
            struct stat st;
            log_error("the last good snapshot (t = %.6g s)%s is in %s/",
                      s->snap_count ? s->snap_times[s->snap_count - 1] : 0.0,
                      stat(ck, &st) == 0 ? " and checkpoint" : "", s->run_dir);
            return -1;
        }
        if (steps_run == 1) s->first_step_wall = log_wall() - w0;
        if (s->t >= s->next_out - eps) {
            while (s->next_out <= s->t + eps) s->next_out += c->output_interval;
            if (sol_snapshot(s)) return -1;
        }
        if (s->t >= s->next_ckpt - eps) {
            while (s->next_ckpt <= s->t + eps) s->next_ckpt += c->checkpoint_interval;
            if (sol_checkpoint(s)) return -1;
        }
        double wall = log_wall() - w0;
        log_progress_update(&pr, s->t, s->step, wall > 0 ? (s->pstep_total - ps0) / wall : 0);
        if (s->max_steps > 0 && steps_run >= s->max_steps) break;
    }
    log_progress_end(&pr);
    if (s->snap_count == 0 || s->snap_times[s->snap_count - 1] < s->t - eps)
        if (sol_snapshot(s)) return -1;
    if (sol_checkpoint(s)) return -1;
    sol_summary(s, log_wall() - w0, s->pstep_total - ps0);
    return 0;
}
