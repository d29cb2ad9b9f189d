/* Flood grids of a terrain study: per column of a grid aligned with the terrain, the
 * water depth, the specific flow rate q and the running maxima and times, updated every step and
 * written to run/grids.h5 (common/grids.h). The depth is the volume of the water in the column
 * over its area, each particle's volume spread over its plan footprint (depth.h); the level is
 * the column's terrain plus that depth. Only the columns that hold particles this step are
 * visited; a dry grid costs nothing per step. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "log.h"
#include "scene.h"
#include "depth.h"
#include "solver.h"

/* One grid column this step, its fields together (the binning touches them all at once). */
struct flood_col {
    double vol, qx, qy;     /* water volume in the column (m3), sum v V / A */
    uint64_t mask;          /* spray filter: occupied vertical bins of height R above the terrain */
    int32_t count;          /* particles whose footprint reaches the column this step */
    uint8_t in_list;        /* in the touched list */
    uint8_t no_terrain;     /* a cell without terrain: no water is counted there */
};

struct flood_state {
    grd_set g;
    int k;                  /* grid cell = k terrain cells */
    double cell, area;      /* grid cell side and area (m, m2) */
    double dx;              /* particle spacing: the side of a particle's footprint */
    double origin[3];
    double threshold;
    int spray;
    int min_particles;      /* columns with fewer particles count as dry */
    /* per-step accumulators by grid cell, reset on the touched cells only */
    struct flood_col *col;  /* per grid cell: this step's column, reset on the touched cells only */
    size_t *touched;
    size_t ntouched;
    double *wx, *wy;        /* a footprint's shares of the cells along x and y (kmax each) */
    long kmax;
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

int flood_setup(solver *s) {
    const case_t *c = &s->cs;
    const ter_grid *t = s->terrain;
    if (!t) return 0;
    struct flood_state *f = calloc(1, sizeof *f);
    if (!f) {
        log_error("out of memory");
        return -1;
    }
    f->k = c->outputs.grid_cell > 0 ? (int)fmax(1, lround(c->outputs.grid_cell / t->gt[1])) : 1;
    f->cell = f->k * t->gt[1];
    f->area = f->cell * f->cell;
    f->dx = s->par.dx;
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
    f->col = calloc(n, sizeof *f->col);
    f->touched = malloc(n * sizeof(size_t));
    f->kmax = (long)ceil(f->dx / f->cell) + 2;
    f->wx = malloc((size_t)f->kmax * sizeof(double));
    f->wy = malloc((size_t)f->kmax * sizeof(double));
    f->sd = malloc(n * sizeof(float));
    f->sqx = malloc(n * sizeof(float));
    f->sqy = malloc(n * sizeof(float));
    if (rc || !f->g.crs_wkt || !f->col || !f->touched || !f->wx || !f->wy || !f->sd || !f->sqx ||
        !f->sqy) {
        log_error("out of memory for the flood grids (%zu x %zu cells)", nx, ny);
        s->flood = f;
        return -1;
    }
    for (size_t r = 0; r < ny; r++)
        for (size_t q = 0; q < nx; q++) {
            double z = flood_cell_z(t, f->k, r, q);
            f->g.field[GRD_TERRAIN_Z][r * nx + q] = z;
            f->col[r * nx + q].no_terrain = isnan(z);
        }
    f->next_series = 0;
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

/* Puts grid cell c in this step's list of touched cells (once). */
static void flood_touch(struct flood_state *f, size_t c) {
    if (f->col[c].in_list) return;
    f->col[c].in_list = 1;
    f->touched[f->ntouched++] = c;
}

/* The cells of an axis of ncell cells of side `cell` (from 0) that the footprint [c - half,
 * c + half] covers: the first into *first, each one's share of the footprint into w; returns
 * how many (at most ceil(2 half / cell) + 1, 0 when it misses the axis). */
static long flood_axis(double c, double half, double cell, long ncell, long *first, double *w) {
    long a = (long)fmax(0, floor((c - half) / cell));
    long b = (long)fmin((double)ncell - 1, floor((c + half) / cell));
    for (long q = a; q <= b; q++)
        w[q - a] = depth_overlap_1d(c, half, (double)q * cell, (double)(q + 1) * cell);
    *first = a;
    return b >= a ? b - a + 1 : 0;
}

/* Adds a particle's volume V and flow V (vx, vy) at map (X, Y) to the cells its footprint
 * covers, each its share (depth.h); cells without terrain get none. */
static void flood_spread(struct flood_state *f, double X, double Y, double V, double vx, double vy) {
    const grd_set *g = &f->g;
    double half = 0.5 * f->dx, va = V / f->area;
    long q0, r0, nq = flood_axis(X - g->gt[0], half, f->cell, (long)g->nx, &q0, f->wx);
    long nr = flood_axis(g->gt[3] - Y, half, f->cell, (long)g->ny, &r0, f->wy);
    for (long i = 0; i < nr; i++)
        for (long j = 0; j < nq; j++) {
            double share = f->wy[i] * f->wx[j];
            size_t c = (size_t)(r0 + i) * g->nx + (size_t)(q0 + j);
            struct flood_col *k = &f->col[c];
            if (share < DEPTH_SHARE_EPS || k->no_terrain) continue;
            flood_touch(f, c);
            k->vol += V * share;
            k->qx += vx * va * share;
            k->qy += vy * va * share;
            k->count++;
        }
}

/* Bins the particles by column: their volume and q over the cells of their footprints (all
 * particles, or with the spray filter those in the compact part of the column they stand in:
 * bins of height R above the terrain up to the first empty one). */
static void flood_bin(solver *s, struct flood_state *f) {
    const part_set *ps = &s->ps;
    double R = s->par.R;
    for (int pass = f->spray ? 0 : 1; pass < 2; pass++)
        for (size_t i = 0; i < ps->n; i++) {
            long cell = flood_cell_of(f, ps->x[0][i], ps->x[1][i]);
            if (cell < 0) continue;
            double zt = f->g.field[GRD_TERRAIN_Z][cell];
            if (isnan(zt)) continue;
            long bin = depth_bin(ps->x[2][i] + f->origin[2], zt, R);
            if (pass == 0) {
                flood_touch(f, (size_t)cell);
                depth_mark(&f->col[cell].mask, bin);
                continue;
            }
            if (f->spray && !depth_compact(f->col[cell].mask, bin)) continue;
            flood_spread(f, ps->x[0][i] + f->origin[0], ps->x[1][i] + f->origin[1],
                         ps->mass[i] / ps->rho[i], ps->v[0][i], ps->v[1][i]);
        }
}

/* water depth of grid cell c this step: the volume in its column over its area */
static double flood_depth(const struct flood_state *f, size_t c) { return f->col[c].vol / f->area; }

/* Clears what the last step touched, so every column is empty again. */
static void flood_reset(struct flood_state *f) {
    for (size_t k = 0; k < f->ntouched; k++) {
        struct flood_col *c = &f->col[f->touched[k]];
        c->vol = c->qx = c->qy = 0;
        c->mask = 0;
        c->count = 0;
        c->in_list = 0;
    }
    f->ntouched = 0;
}

double flood_depth_at(const solver *s, double x, double y) {
    const struct flood_state *f = s->flood;
    long c = f ? flood_cell_of(f, x, y) : -1;
    return c < 0 || isnan(f->g.field[GRD_TERRAIN_Z][c]) ? NAN : flood_depth(f, (size_t)c);
}

/* Updates grid cell c's maxima, times and wet duration from this step's column (after the
 * min_particles filter, which empties a column reached by too few particles). */
static void flood_update_cell(struct flood_state *f, size_t c, double t, double dt) {
    grd_set *g = &f->g;
    struct flood_col *k = &f->col[c];
    if (k->count < f->min_particles) k->vol = k->qx = k->qy = 0;
    double d = flood_depth(f, c), q = hypot(k->qx, k->qy);
    if (d > g->field[GRD_MAX_DEPTH][c]) {
        g->field[GRD_MAX_DEPTH][c] = d;
        g->field[GRD_T_MAX_DEPTH][c] = t;
    }
    double level = g->field[GRD_TERRAIN_Z][c] + d;
    if (d > 0 && !(level <= g->field[GRD_MAX_LEVEL][c])) g->field[GRD_MAX_LEVEL][c] = level;
    g->field[GRD_MAX_Q][c] = fmax(g->field[GRD_MAX_Q][c], q);
    g->field[GRD_MAX_HAZARD][c] = fmax(g->field[GRD_MAX_HAZARD][c], grd_hazard_rating(d, q));
    if (d > 0) g->field[GRD_MAX_SPEED][c] = fmax(g->field[GRD_MAX_SPEED][c], q / d);
    if (d >= f->threshold) {
        if (isnan(g->field[GRD_ARRIVAL][c])) g->field[GRD_ARRIVAL][c] = t;
        g->field[GRD_WET_DURATION][c] += dt;
    }
}

/* Appends this step's depth and q to the series when a grid_interval is due. */
static void flood_series(solver *s, struct flood_state *f) {
    grd_set *g = &f->g;
    double t = s->t, eps = 1e-9 * s->cs.t_end;
    if (t < f->next_series - eps) return;
    size_t n = g->nx * g->ny;
    for (size_t c = 0; c < n; c++) {
        f->sd[c] = isnan(g->field[GRD_TERRAIN_Z][c]) ? NAN : 0;
        f->sqx[c] = f->sqy[c] = 0;
    }
    for (size_t k = 0; k < f->ntouched; k++) {
        size_t c = f->touched[k];
        f->sd[c] = (float)flood_depth(f, c);
        f->sqx[c] = (float)f->col[c].qx;
        f->sqy[c] = (float)f->col[c].qy;
    }
    if (grd_append(g, t, f->sd, f->sqx, f->sqy) == 0)
        while (f->next_series <= t + eps) f->next_series += s->cs.outputs.grid_interval;
}

void flood_step(solver *s) {
    struct flood_state *f = s->flood;
    if (!f) return;
    flood_reset(f);
    flood_bin(s, f);
    for (size_t k = 0; k < f->ntouched; k++) flood_update_cell(f, f->touched[k], s->t, s->dt);
    flood_series(s, f);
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
    free(f->col);
    free(f->touched);
    free(f->wx);
    free(f->wy);
    free(f->sd);
    free(f->sqx);
    free(f->sqy);
    free(f);
    s->flood = NULL;
}
