/* Solver set-up, the run loop with outputs and checkpoints, and the instability detector. */
#include <errno.h>
#include <float.h>
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/statvfs.h>

#include "bed.h"
#include "log.h"
#include "scene.h"
#include "simd.h"
#include "wall.h"

static double *sol_alloc_f64(size_t n) { return calloc(n + 1, sizeof(double)); }

/* the per-particle arrays beside the state, for ps.cap particles (the inlets' room included) */
static int sol_alloc_arrays(solver *s) {
    size_t n = s->ps.cap;
    for (int a = 0; a < s->par.dim; a++) {
        s->a[a] = sol_alloc_f64(n);
        s->su[a] = calloc(n + 1, sizeof(float));
        if (!s->a[a] || !s->su[a]) return -1;
    }
    s->drho = sol_alloc_f64(n);
    s->sp = calloc(n + 1, sizeof(float));
    s->gam = calloc(n + 1, sizeof(float));
    if (!s->drho || !s->sp || !s->gam) return -1;
    return integrate_alloc(s);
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

#define SOL_SNAPSHOT_BYTES_PER_PARTICLE 77.0 /* 9 doubles, the id and the kind */
#define SOL_SNAPSHOTS_WARN 10000

/* The snapshots the run will write (t_end / output_interval, each the particles' fields): more
 * than SOL_SNAPSHOTS_WARN is warned of with their number and size, and more bytes than the run
 * directory's file system has free is refused before the run starts. 0, or -1 after log_error. */
static int sol_check_outputs(const solver *s) {
    const case_t *c = &s->cs;
    double n = floor(c->t_end / c->output_interval + 1e-9) + 1;
    double each = (double)s->n_ids * SOL_SNAPSHOT_BYTES_PER_PARTICLE + 16384, all = n * each;
    struct statvfs fs;
    double free_b = statvfs(s->run_dir, &fs) == 0 ? (double)fs.f_bavail * (double)fs.f_frsize : -1;
    if (free_b >= 0 && all > free_b) {
        log_error("%s: [run] t_end = %g s at output_interval = %g s makes %.0f snapshots of about "
                  "%.3g MB, %.3g GB in all, more than the %.3g GB free for %s: a larger "
                  "output_interval",
                  s->case_path, c->t_end, c->output_interval, n, each / 1e6, all / 1e9,
                  free_b / 1e9, s->run_dir);
        return -1;
    }
    if (n > SOL_SNAPSHOTS_WARN)
        log_warn("%s: [run] output_interval = %g s makes %.0f snapshots of about %.3g MB (%.3g GB "
                 "in all)",
                 s->case_path, c->output_interval, n, each / 1e6, all / 1e9);
    return 0;
}

/* The particle file must be made at the case's dx and h: the solver's h follows the case, and a
 * file made at another spacing would run with particles of the wrong volume. 0, or -1 after
 * log_error. */
static int sol_check_spacing(const solver *s) {
    const case_t *c = &s->cs;
    double h = c->h_over_dx * c->dx;
    if (fabs(s->ps.dx - c->dx) > 1e-9 * c->dx || fabs(s->ps.h - h) > 1e-9 * h) {
        log_error("%s: dx %g m and h %g m, but %s was made with dx %g m and h %g m: rerun "
                  "spate-particles on this case",
                  s->case_path, c->dx, h, s->part_path, s->ps.dx, s->ps.h);
        return -1;
    }
    return 0;
}

/* A terrain study's terrain, read once from its scene (--scene, default scene.h5) into
 * s->terrain for the modules that need it; nothing for a lab case. 0, or -1 after log_error. */
static int sol_read_terrain(solver *s) {
    if (!s->cs.terrain.line) return 0;
    s->terrain = calloc(1, sizeof *s->terrain);
    if (!s->terrain) {
        log_error("out of memory");
        return -1;
    }
    return scene_read_terrain(s->scene_path ? s->scene_path : "scene.h5", s->terrain);
}

int sol_setup(solver *s) {
    if (case_load(s->case_path, &s->cs)) return -1;
    const case_t *c = &s->cs;
    if (part_read_file(s->part_path, &s->ps)) return -1;
    if (boundary_read_file(s->bnd_path, &s->bnd)) return -1;
    if (s->ps.dim != c->dim || s->bnd.dim != c->dim) {
        log_error("%s: dim %d, but %s has dim %d and %s dim %d", s->case_path, c->dim,
                  s->part_path, s->ps.dim, s->bnd_path, s->bnd.dim);
        return -1;
    }
    if (s->ps.n == 0) {
        log_error("%s: no particles", s->part_path);
        return -1;
    }
    if (part_check(&s->ps, s->part_path) || sol_check_spacing(s)) return -1;
    s->par.dim = c->dim;
    s->par.vert = case_vertical(c);
    s->par.dx = c->dx;
    s->par.h = c->h_over_dx * c->dx;
    s->par.R = 2 * s->par.h;
    s->par.rho0 = c->rho0;
    s->par.theta_p = c->theta_p;
    s->par.theta_u = c->theta_u;
    s->par.smoothing = c->theta_p > 0 || c->theta_u > 0;
    s->par.cfl = c->cfl;
    s->par.cv = c->cv;
    s->par.t_end = c->t_end;
    s->par.rho_min = c->rho_min;
    s->par.rho_max = c->rho_max;
    s->par.dt_min = c->dt_min;
    s->par.outflow = c->outflow;
    /* a terrain study's particle file names its deepest water column, for c0 = auto; its CRS
     * and local origin pass on to every run file */
    hid_t pf = h5f_open(s->part_path, "particles", PART_SCHEMA_VERSION);
    if (pf < 0) return -1;
    int bad = sol_read_georef(s, pf);
    if (!bad && h5f_exists(pf, "particles") > 0 &&
        H5Aexists_by_name(pf, "particles", "water_column", H5P_DEFAULT) > 0)
        h5f_attr_get_f64(pf, "particles", "water_column", &s->cs.water_column, 1);
    h5f_close(pf);
    if (bad) return -1;
    s->par.c0 = case_sound_speed(c);
    if (!(s->par.c0 > 0)) return -1;
    for (int a = 0; a < 3; a++) {
        s->par.g[a] = a < s->par.dim ? c->gravity[a] : 0;
        s->par.fb[a] = a < s->par.dim ? c->body_force[a] : 0;
    }
    /* the physics variants' parameters (viscosity, diffusion, EOS, kernel, integrator), their
     * rows and checks (physics.c) */
    if (phys_setup(s)) return -1;
    s->n_ids = s->ps.n;
    if (cells_setup(s) || inout_setup(s) || cells_bin_faces(s)) return -1;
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
    if (sol_mkdir(s->run_dir) || sol_check_outputs(s)) return -1;
    if (sol_read_terrain(s) || flood_setup(s) || monitor_setup(s) || bed_setup(s) ||
        ground_setup(s))
        return -1;
    if (c->numerics_note[0])
        log_info("numerics of a terrain study (SPHERA's set for field-scale dam breaks; a key in "
                 "[numerics] wins): %s", c->numerics_note);
    char phys[512];
    phys_describe(s, phys, sizeof phys);
    log_info("%zu particles, %zu faces, dx %.4g m, h %.4g m, c0 %.4g m/s, %s", s->ps.n, s->bnd.nf,
             s->par.dx, s->par.h, s->par.c0, phys);
    return 0;
}

void sol_free(solver *s) {
    for (int a = 0; a < 3; a++) {
        free(s->a[a]);
        free(s->su[a]);
    }
    free(s->drho);
    free(s->sp);
    free(s->gam);
    wall_of(s)->release(s);
    integrate_free(s);
    for (int k = 0; k < SOL_SPARES; k++) free(s->alt_f64[k]);
    free(s->alt_id);
    free(s->alt_kind);
    free(s->crs_wkt);
    free(s->snap_times);
    free(s->snap_n);
    flood_free(s);
    ground_free(s);
    bed_free(s);
    monitor_free(s);
    if (s->terrain) ter_free(s->terrain);
    free(s->terrain);
    inout_free(s);
    interact_free(s);
    balance_free(&s->bal);
    cells_free(&s->grid);
    part_free(&s->ps);
    boundary_free(&s->bnd);
}

/* the run's totals; the rates are this run's (after --restart, the steps since the restart over
 * this run's wall time) */
static void sol_summary(solver *s, double wall, double psteps) {
    double rate = wall > 0 ? psteps / wall : 0, prate = wall > 0 ? s->stats.pairs_total / wall : 0;
    char wstats[128];
    wall_of(s)->stats(s, wstats, sizeof wstats);
    log_info("done: %ld steps, %zu particles, t = %.6g s, wall %.3f s, %.4g particle-steps/s, "
             "%.4g pair interactions/s, %s, %ld wall reflections, %ld evaluations masked "
             "behind thin walls",
             s->step, s->ps.n, s->t, wall, rate, prate, wstats, s->stats.reflections,
             s->vis.masked);
    if (s->cs.outflow)
        log_info("outflow: %ld particles, %.6g m3 left the domain", s->stats.outflow_count,
                 s->stats.outflow_volume);
    inout_summary(s, NULL);
    ground_summary(s, NULL);
    char path[1100];
    snprintf(path, sizeof path, "%s/summary.txt", s->run_dir);
    FILE *f = fopen(path, "w");
    if (!f) return;
    fprintf(f, "steps = %ld\nparticles = %zu\nt = %.9g\nwall_s = %.6f\nparticle_steps_per_s = %.6g\n"
               "pair_interactions_per_s = %.6g\nthreads = %d\nreflections = %ld\n"
               "outflow_particles = %ld\noutflow_volume_m3 = %.9g\noutput_wall_s = %.6f\n"
               "first_step_wall_s = %.6f\nmasked_evaluations = %ld\nbed_limited_evaluations = %ld\n",
            s->step, s->ps.n, s->t, wall, rate, prate, s->threads, s->stats.reflections,
            s->stats.outflow_count, s->stats.outflow_volume, s->stats.output_wall,
            s->stats.first_step_wall, s->vis.masked, bed_limited(s));
    inout_summary(s, f);
    ground_summary(s, f);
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
    ground_check(s);
    s->stats.output_wall += log_wall() - w;
    return rc;
}

static int sol_checkpoint(solver *s) {
    double w = log_wall();
    h5f_set_deflate(s->cs.snapshot_deflate);
    int rc = out_checkpoint(s);
    h5f_set_deflate(H5F_DEFLATE_DEFAULT);
    rc = rc || flood_write(s) || monitor_write(s) || inout_write(s);
    s->stats.output_wall += log_wall() - w;
    return rc;
}

int sol_run(solver *s) {
    const case_t *c = &s->cs;
    double t_end = c->t_end, eps = 1e-9 * t_end;
    if (s->step == 0 && s->snap_count == 0 && sol_snapshot(s)) return -1;
    log_progress pr;
    log_progress_start(&pr, s->t, t_end);
    double w0 = log_wall(), ps0 = s->stats.pstep_total;
    /* the loop's outputs only: not the snapshot of the state at rest above */
    s->stats.output_wall = 0;
    long steps_run = 0;
    while (s->t < t_end - eps) {
        if (integrate_step(s)) {
            log_progress_end(&pr);
            return -1;
        }
        s->step++;
        steps_run++;
        s->t += s->dt;
        s->stats.pstep_total += (double)s->ps.n;
        flood_step(s); /* before the outflow: water leaving this step still counts */
        if (monitor_step(s)) {
            log_progress_end(&pr);
            return -1;
        }
        check_outflow(s);
        inout_step(s); /* outlets, then the inlets' new particles */
        if (s->ps.n == 0) {
            log_progress_end(&pr);
            log_info("every particle has left the domain at t = %.6g s", s->t);
            break;
        }
        if (check_state(s)) {
            log_progress_end(&pr);
            char ck[1100];
            snprintf(ck, sizeof ck, "%s/checkpoint.h5", s->run_dir);
            struct stat st;
            log_error("the last good snapshot (t = %.6g s)%s is in %s/",
                      s->snap_count ? s->snap_times[s->snap_count - 1] : 0.0,
                      stat(ck, &st) == 0 ? " and checkpoint" : "", s->run_dir);
            return -1;
        }
        if (steps_run == 1) s->stats.first_step_wall = log_wall() - w0;
        if (s->t >= s->next_out - eps) {
            while (s->next_out <= s->t + eps) s->next_out += c->output_interval;
            if (sol_snapshot(s)) return -1;
        }
        if (s->t >= s->next_ckpt - eps) {
            while (s->next_ckpt <= s->t + eps) s->next_ckpt += c->checkpoint_interval;
            if (sol_checkpoint(s)) return -1;
        }
        double wall = log_wall() - w0;
        log_progress_update(&pr, s->t, s->step, wall > 0 ? (s->stats.pstep_total - ps0) / wall : 0);
        if (s->max_steps > 0 && steps_run >= s->max_steps) break;
    }
    log_progress_end(&pr);
    if (s->snap_count == 0 || s->snap_times[s->snap_count - 1] < s->t - eps)
        if (sol_snapshot(s)) return -1;
    if (sol_checkpoint(s)) return -1;
    sol_summary(s, log_wall() - w0, s->stats.pstep_total - ps0);
    return 0;
}
