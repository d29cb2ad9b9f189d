/* Flood grids of a terrain study: per column of a grid aligned with the terrain, the
 * water depth, the specific flow rate q and the running maxima and times, updated every step and
 * written to run/grids.h5 (common/grids.h). Only the columns that hold particles this step are
 * visited; a dry grid costs nothing per step. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "log.h"
#include "scene.h"
#include "solver.h"

struct flood_state {
    grd_set g;
    int k;                  /* grid cell = k terrain cells */
    double cell, area;      /* grid cell side and area (m, m2) */
    double origin[3];
    double threshold;
    int spray;
    int min_particles;      /* columns with fewer particles count as dry */
    /* per-step accumulators by grid cell, reset on the touched cells only */
    double *top, *qx, *qy;  /* free-surface elevation (map), sum v V / A */
    uint64_t *mask;         /* spray filter: occupied vertical bins of height R above the terrain */
    int32_t *count;         /* particles counted in the column this step */
    size_t *touched;
    size_t ntouched;
    uint8_t *in_list;
    float *sd, *sqx, *sqy;  /* a dense slice for the time series */
    double next_series;
};

/* Terrain elevation of grid cell (r, c): the mean of its k x k terrain cells with data (NaN when
 * none has). */
static double flood_cell_z(const ter_grid *t, int k, size_t r, size_t c) {
    double s = 0;
    int n = 0;
    for (size_t i = r * k; i < (r + 1) * k && i < t->ny; i++)
        for (size_t j = c * k; j < (c + 1) * k && j < t->nx; j++) {
            double z = t->z[i * t->nx + j];
            if (!isnan(z)) {
                s += z;
                n++;
            }
        }
    return n ? s / n : NAN;
}

int flood_setup(solver *s, const char *scene_path) {
    const case_t *c = &s->cs;
    if (!c->terrain.line) return 0;
    scene_t sc;
    memset(&sc, 0, sizeof sc);
    if (scene_read_file(scene_path, &sc)) return -1;
    struct flood_state *f = calloc(1, sizeof *f);
    if (!f) {
        scene_free(&sc);
        log_error("out of memory");
        return -1;
    }
    const ter_grid *t = &sc.t;
    f->k = c->outputs.grid_cell > 0 ? (int)fmax(1, lround(c->outputs.grid_cell / t->gt[1])) : 1;
    f->cell = f->k * t->gt[1];
    f->area = f->cell * f->cell;
    memcpy(f->origin, t->origin, sizeof f->origin);
    f->threshold = c->outputs.threshold;
    f->spray = c->outputs.spray_filter;
    f->min_particles = (int)lround(c->outputs.min_particles);
    if (f->min_particles < 1) f->min_particles = 1;
    size_t nx = (t->nx + f->k - 1) / f->k, ny = (t->ny + f->k - 1) / f->k, n = nx * ny;
    double gt[6] = {t->gt[0], f->cell, 0, t->gt[3], 0, -f->cell};
    int rc = grd_alloc(&f->g, nx, ny, gt);
    f->g.crs_wkt = strdup(t->crs_wkt);
    memcpy(f->g.origin, t->origin, sizeof f->g.origin);
    f->g.threshold = f->threshold;
    f->top = malloc(n * sizeof(double));
    f->qx = calloc(n, sizeof(double));
    f->qy = calloc(n, sizeof(double));
    f->mask = calloc(n, sizeof(uint64_t));
    f->count = calloc(n, sizeof(int32_t));
    f->touched = malloc(n * sizeof(size_t));
    f->in_list = calloc(n, 1);
    f->sd = malloc(n * sizeof(float));
    f->sqx = malloc(n * sizeof(float));
    f->sqy = malloc(n * sizeof(float));
    if (rc || !f->g.crs_wkt || !f->top || !f->qx || !f->qy || !f->mask || !f->count || !f->touched ||
        !f->in_list || !f->sd || !f->sqx || !f->sqy) {
        log_error("out of memory for the flood grids (%zu x %zu cells)", nx, ny);
        scene_free(&sc);
        s->flood = f;
        return -1;
    }
    for (size_t r = 0; r < ny; r++)
        for (size_t q = 0; q < nx; q++) f->g.field[GRD_TERRAIN_Z][r * nx + q] = flood_cell_z(t, f->k, r, q);
    for (size_t i = 0; i < n; i++) f->top[i] = -INFINITY;
    f->next_series = 0;
    scene_free(&sc);
    s->flood = f;
    log_info("flood grids: %zu x %zu cells of %g m, wet from %g m of water%s", nx, ny, f->cell,
             f->threshold, f->spray ? ", spray filter on" : "");
    return 0;
}

/* grid cell of local position (x, y), or -1 outside the grid */
static long flood_cell_of(const struct flood_state *f, double x, double y) {
    const grd_set *g = &f->g;
    double X = x + f->origin[0], Y = y + f->origin[1];
    if (!isfinite(X) || !isfinite(Y)) return -1;
    double cq = floor((X - g->gt[0]) / g->gt[1]), rq = floor((Y - g->gt[3]) / g->gt[5]);
    if (cq < 0 || rq < 0 || cq >= (double)g->nx || rq >= (double)g->ny) return -1;
    return (long)rq * (long)g->nx + (long)cq;
}

/* Bins the particles by column: top of the water (all particles, or with the spray filter the
 * compact part: bins of height R above the terrain up to the first empty one) and q. */
static void flood_bin(solver *s, struct flood_state *f) {
    const part_set *ps = &s->ps;
    double half = 0.5 * s->par.dx, R = s->par.R;
    f->ntouched = 0;
    for (int pass = 0; pass < (f->spray ? 2 : 1); pass++)
        for (size_t i = 0; i < ps->n; i++) {
            long cell = flood_cell_of(f, ps->x[0][i], ps->x[1][i]);
            if (cell < 0) continue;
            double zt = f->g.field[GRD_TERRAIN_Z][cell];
            if (isnan(zt)) continue;
            double z = ps->x[2][i] + f->origin[2];
            long bin = (long)floor((z - zt) / R);
            if (bin < 0) bin = 0;
            if (pass == 0 && !f->in_list[cell]) {
                f->in_list[cell] = 1;
                f->touched[f->ntouched++] = (size_t)cell;
            }
            if (f->spray && pass == 0) {
                if (bin < 64) f->mask[cell] |= (uint64_t)1 << bin;
                continue;
            }
            if (f->spray) { /* compact: below the first empty bin */
                uint64_t m = f->mask[cell];
                int first_empty = m == UINT64_MAX ? 64 : __builtin_ctzll(~m);
                if (bin >= first_empty) continue;
            }
            double V = ps->mass[i] / ps->rho[i];
            f->count[cell]++;
            f->top[cell] = fmax(f->top[cell], z + half);
            f->qx[cell] += ps->v[0][i] * V / f->area;
            f->qy[cell] += ps->v[1][i] * V / f->area;
        }
}

/* water depth of grid cell c this step: its water top over its terrain, 0 without water */
static double flood_depth(const struct flood_state *f, size_t c) {
    return isfinite(f->top[c]) ? fmax(f->top[c] - f->g.field[GRD_TERRAIN_Z][c], 0) : 0;
}

void flood_step(solver *s) {
    struct flood_state *f = s->flood;
    if (!f) return;
    flood_bin(s, f);
    double t = s->t, dt = s->dt;
    grd_set *g = &f->g;
    for (size_t k = 0; k < f->ntouched; k++) {
        size_t c = f->touched[k];
        if (f->count[c] < f->min_particles) { /* too few particles: dry, like an empty column */
            f->top[c] = -INFINITY;
            f->qx[c] = f->qy[c] = 0;
        }
        double d = flood_depth(f, c), q = hypot(f->qx[c], f->qy[c]);
        if (d > g->field[GRD_MAX_DEPTH][c]) {
            g->field[GRD_MAX_DEPTH][c] = d;
            g->field[GRD_T_MAX_DEPTH][c] = t;
        }
        if (isfinite(f->top[c]) && !(f->top[c] <= g->field[GRD_MAX_LEVEL][c]))
            g->field[GRD_MAX_LEVEL][c] = f->top[c];
        g->field[GRD_MAX_Q][c] = fmax(g->field[GRD_MAX_Q][c], q);
        g->field[GRD_MAX_HAZARD][c] = fmax(g->field[GRD_MAX_HAZARD][c], grd_hazard_rating(d, q));
        if (d > 0) g->field[GRD_MAX_SPEED][c] = fmax(g->field[GRD_MAX_SPEED][c], q / d);
        if (d >= f->threshold) {
            if (isnan(g->field[GRD_ARRIVAL][c])) g->field[GRD_ARRIVAL][c] = t;
            g->field[GRD_WET_DURATION][c] += dt;
        }
    }
    if (t >= f->next_series - 1e-9 * s->cs.t_end) {
        size_t n = g->nx * g->ny;
        for (size_t c = 0; c < n; c++) {
            f->sd[c] = isnan(g->field[GRD_TERRAIN_Z][c]) ? NAN : 0;
            f->sqx[c] = f->sqy[c] = 0;
        }
        for (size_t k = 0; k < f->ntouched; k++) {
            size_t c = f->touched[k];
            f->sd[c] = (float)flood_depth(f, c);
            f->sqx[c] = (float)f->qx[c];
            f->sqy[c] = (float)f->qy[c];
        }
        if (grd_append(g, t, f->sd, f->sqx, f->sqy) == 0)
            while (f->next_series <= t + 1e-9 * s->cs.t_end) f->next_series += s->cs.outputs.grid_interval;
    }
    for (size_t k = 0; k < f->ntouched; k++) { /* reset what this step touched */
        size_t c = f->touched[k];
        f->top[c] = -INFINITY;
        f->qx[c] = f->qy[c] = 0;
        f->mask[c] = 0;
        f->count[c] = 0;
        f->in_list[c] = 0;
    }
}

int flood_write(solver *s) {
    struct flood_state *f = s->flood;
    if (!f) return 0;
    char path[1100], inputs[2048] = "";
    snprintf(path, sizeof path, "%s/grids.h5", s->run_dir);
    h5f_input_line(inputs, sizeof inputs, "case", s->case_path);
    h5f_input_line(inputs, sizeof inputs, "particles", s->part_path);
    return grd_write_file(path, &f->g, inputs);
}

int flood_restart(solver *s) {
    struct flood_state *f = s->flood;
    if (!f) return 0;
    char path[1100];
    snprintf(path, sizeof path, "%s/grids.h5", s->run_dir);
    grd_set g;
    memset(&g, 0, sizeof g);
    if (grd_read_file(path, &g)) return -1;
    if (g.nx != f->g.nx || g.ny != f->g.ny) {
        log_error("%s: %zu x %zu cells, but the case makes %zu x %zu", path, g.nx, g.ny, f->g.nx,
                  f->g.ny);
        grd_free(&g);
        return -1;
    }
    /* keep what the run had reached at its checkpoint: series times after it are dropped */
    size_t keep = 0;
    while (keep < g.nt && g.time[keep] <= s->t + 1e-9 * s->cs.t_end) keep++;
    g.nt = keep;
    grd_free(&f->g);
    f->g = g;
    f->next_series = keep ? g.time[keep - 1] + s->cs.outputs.grid_interval : 0;
    return 0;
}

void flood_free(solver *s) {
    struct flood_state *f = s->flood;
    if (!f) return;
    grd_free(&f->g);
    free(f->top);
    free(f->qx);
    free(f->qy);
    free(f->mask);
    free(f->count);
    free(f->touched);
    free(f->in_list);
    free(f->sd);
    free(f->sqx);
    free(f->sqy);
    free(f);
    s->flood = NULL;
}
