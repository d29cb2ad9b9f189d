/* SA-SPH, the semi-analytic boundary method (wall.h's interface; SPHERA v9 section 2.1): the
 * boundary terms of every particle whose cell sees a face, from common/sabound.c's integrals.
 *
 * s->sa.bt_of[i] points to particle i's terms, or is NULL where no face is within R, so such
 * particles pay nothing, in time or memory:
 * - boundary_refresh = 0 (the default): terms are recomputed every step into one pool per
 *   thread with one slot per particle near a face this step, so the memory is proportional to
 *   the particles near walls, not to all of them;
 * - boundary_refresh > 0: terms live by particle id (bt[id]), and terms from a ray sweep
 *   (edges, corners, tiled terrain) are kept while the particle stays within refresh * dx of
 *   where they were computed (bcx). A particle next to one plane gets its terms from the plane
 *   tables every step. This pool is part of the checkpoint (/solver/bt, bcx, bcv), so a
 *   restart repeats the same refresh decisions bit for bit.
 * Either way, every particle notes the sides of the near faces' planes it lies on
 * (vis_seen_note), and the cells that hold a face seen from both sides are marked for the pair
 * loop's visibility mask (vis_mark_cells, visibility.h). */
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "h5f.h"
#include "log.h"
#include "wall.h"

/* The per-particle term pointers and pools, and the visibility rule's state. */
static int wall_sa_alloc(solver *s) {
    wall_sa_state *w = &s->sa;
    size_t n = s->ps.cap; /* slots, the inlets' room included */
    w->bt_of = calloc(n + 1, sizeof *w->bt_of);
    w->npool = omp_get_max_threads();
    w->pool = calloc((size_t)w->npool, sizeof *w->pool);
    w->pool_of = calloc((size_t)w->npool, sizeof *w->pool_of);
    w->pool_cap = calloc((size_t)w->npool, sizeof *w->pool_cap);
    int bad = !w->bt_of || !w->pool || !w->pool_of || !w->pool_cap;
    n = s->n_ids; /* by id */
    if (w->refresh > 0) {
        w->bt = calloc(n + 1, sizeof(sab_terms));
        w->bcx = calloc(3 * n + 1, sizeof(double));
        w->bcv = calloc(n + 1, 1);
        bad = bad || !w->bt || !w->bcx || !w->bcv;
    }
    if (bad) {
        log_error("out of memory for boundary terms of %zu particles", n);
        return -1;
    }
    return vis_alloc(s);
}

/* The method's set-up: the faces' geometry and the integral tables (sab_init, sab_set_faces),
 * the wall's equivalent of Monaghan's viscosity, and the per-particle term pointers and pools
 * (wall_sa_alloc). */
static int wall_sa_setup(solver *s) {
    wall_sa_state *w = &s->sa;
    const case_t *c = &s->cs;
    /* Monaghan viscosity equals nu = alpha h c / (2 (d + 2)) in the continuum limit (Monaghan
     * 2005); the wall term uses that equivalent viscosity */
    w->nu_art_wall = c->alpha * s->par.h * s->par.c0 / (2.0 * (s->par.dim + 2));
    w->refresh = c->boundary_refresh;
    w->drag = s->par.wall_drag; /* its row of the physics table */
    w->react_k = s->par.wall_reaction * s->par.c0 * s->par.c0 / s->par.h;
    if (sab_init(&w->sab, &s->par.k, c->boundary_rays) || sab_set_faces(&w->sab, &s->bnd)) {
        log_error("%s: cannot set up the boundary integrals", s->bnd_path);
        return -1;
    }
    return wall_sa_alloc(s);
}

static void wall_sa_release(solver *s) {
    wall_sa_state *w = &s->sa;
    for (int t = 0; t < w->npool; t++) {
        if (w->pool) free(w->pool[t]);
        if (w->pool_of) free(w->pool_of[t]);
    }
    free(w->pool);
    free(w->pool_of);
    free(w->pool_cap);
    free(w->bt_of);
    free(w->bt);
    free(w->bcx);
    free(w->bcv);
    sab_free(&w->sab);
    memset(w, 0, sizeof *w);
    vis_free(s);
}

/* the faces of particle i's cell, or none */
static inline int wall_sa_faces(const solver *s, size_t i, const int32_t **cand) {
    const cells_grid *g = &s->grid;
    size_t c = cells_cell_of(g, s->par.dim, s->ps.x, i);
    *cand = g->fidx + g->fstart[c];
    return (int)(g->fstart[c + 1] - g->fstart[c]);
}

/* Room for the near faces of a cell's particle (s->vis.maxlist), the sides' scratch of one
 * thread; 0 or -1. */
static int wall_sa_seen_alloc(const solver *s, sab_seen *seen) {
    size_t k = (size_t)s->vis.maxlist + 1;
    seen->face = malloc(k * sizeof *seen->face);
    seen->side = malloc(k);
    seen->n = 0;
    return seen->face && seen->side ? 0 : -1;
}

/* the sides seen (sab_compute_seen) noted for the visibility rule */
static inline void wall_sa_note(solver *s, const sab_seen *seen) {
    for (int k = 0; k < seen->n; k++) vis_seen_note(&s->vis, seen->face[k], seen->side[k]);
}

/* boundary_refresh > 0: terms by id, swept ones reused near where they were computed */
static int wall_sa_update_by_id(solver *s) {
    wall_sa_state *w = &s->sa;
    size_t n = s->ps.n;
    double lim2 = w->refresh * s->par.dx * w->refresh * s->par.dx;
    long sweeps = 0;
    int err = 0;
#pragma omp parallel reduction(+ : sweeps, err)
    {
        sab_seen seen;
        if (wall_sa_seen_alloc(s, &seen)) err = 1;
#pragma omp for schedule(static)
        for (size_t i = 0; i < n; i++) {
            const int32_t *cand;
            int ncand = wall_sa_faces(s, i, &cand);
            int32_t id = s->ps.id[i];
            w->bt_of[i] = NULL;
            if (ncand == 0) {
                w->bcv[id] = 0;
                continue;
            }
            if (err) continue;
            double x0[3] = {s->ps.x[0][i], s->ps.x[1][i], s->par.dim == 3 ? s->ps.x[2][i] : 0};
            if (w->bcv[id]) {
                const double *xr = w->bcx + 3 * (size_t)id;
                double d2 = (x0[0] - xr[0]) * (x0[0] - xr[0]) + (x0[1] - xr[1]) * (x0[1] - xr[1]) +
                            (x0[2] - xr[2]) * (x0[2] - xr[2]);
                if (d2 < lim2) {
                    w->bt_of[i] = &w->bt[id];
                    if (sab_near_seen(&w->sab, x0, cand, ncand, &seen)) err = 1;
                    else wall_sa_note(s, &seen);
                    continue;
                }
            }
            int kind = sab_compute_seen(&w->sab, x0, cand, ncand, &w->bt[id], &seen);
            if (kind < 0) {
                err = 1;
                continue;
            }
            wall_sa_note(s, &seen);
            w->bcv[id] = kind == SAB_SWEEP;
            if (kind == SAB_SWEEP) {
                for (int a = 0; a < 3; a++) w->bcx[3 * (size_t)id + a] = x0[a];
                sweeps++;
            }
            if (kind != SAB_NONE) w->bt_of[i] = &w->bt[id];
        }
        free(seen.face);
        free(seen.side);
    }
    w->sweeps += sweeps;
    return err ? -1 : 0;
}

/* Room in thread t's pool for k + 1 terms (grown by an eighth when full: the near count drifts
 * slowly); 0 or -1 when out of memory. */
static int wall_sa_pool_room(wall_sa_state *w, int t, size_t k) {
    if (k < w->pool_cap[t]) return 0;
    size_t cap = k + k / 8 + 16;
    sab_terms *p = realloc(w->pool[t], cap * sizeof(sab_terms));
    if (p) w->pool[t] = p;
    uint32_t *q = realloc(w->pool_of[t], cap * sizeof(uint32_t));
    if (q) w->pool_of[t] = q;
    if (!p || !q) return -1;
    w->pool_cap[t] = cap;
    return 0;
}

/* the first of the cells with faces (fcell) whose particles reach past particle i */
static size_t wall_sa_first_fcell(const cells_grid *g, size_t i) {
    size_t lo = 0, hi = g->nfcell;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (g->start[g->fcell[mid] + 1] > i) hi = mid;
        else lo = mid + 1;
    }
    return lo;
}

/* boundary_refresh = 0: every near particle's terms afresh, into its thread's pool. Only the
 * particles of the cells that have faces are visited (the cells are sorted, so a cell's
 * particles are one index range): looking up every particle's cell cost as much as the terms
 * themselves on the 2D dam break (57 of 116 us per step at 12,800 particles). A pool holds
 * only the particles that have a face within R, not all those whose cell sees one (about twice
 * as many). */
static int wall_sa_update_compact(solver *s) {
    wall_sa_state *w = &s->sa;
    size_t n = s->ps.n;
    const cells_grid *g = &s->grid;
    long sweeps = 0;
    int err = 0;
    /* the particles near walls come in runs (the bed rows sort first): cut by measured time */
    int nt = w->npool < balance_threads() ? w->npool : balance_threads();
    double *cut = balance_cuts(s, BALANCE_WALL, nt), tm[SOL_MAX_THREADS] = {0};
    size_t done[SOL_MAX_THREADS] = {0};
    if (!cut) return -1;
#pragma omp parallel num_threads(nt) reduction(+ : sweeps, err)
    {
        int t = omp_get_thread_num();
        double w0 = omp_get_wtime();
        size_t i0, i1, k = 0;
        sab_seen seen;
        if (wall_sa_seen_alloc(s, &seen)) err = 1;
        balance_cut_range(cut, nt, n, &i0, &i1);
        memset(w->bt_of + i0, 0, (i1 - i0) * sizeof *w->bt_of);
        for (size_t q = wall_sa_first_fcell(g, i0); !err && q < g->nfcell; q++) {
            size_t c = g->fcell[q];
            if (g->start[c] >= i1) break;
            const int32_t *cand = g->fidx + g->fstart[c];
            int ncand = (int)(g->fstart[c + 1] - g->fstart[c]);
            size_t a = g->start[c] > i0 ? g->start[c] : i0;
            size_t b = g->start[c + 1] < i1 ? g->start[c + 1] : i1;
            for (size_t i = a; i < b; i++) {
                if (wall_sa_pool_room(w, t, k)) { /* room for this particle's terms first */
                    err = 1;
                    break;
                }
                double x0[3] = {s->ps.x[0][i], s->ps.x[1][i], s->par.dim == 3 ? s->ps.x[2][i] : 0};
                int kind = sab_compute_seen(&w->sab, x0, cand, ncand, &w->pool[t][k], &seen);
                if (kind < 0) err = 1;
                else wall_sa_note(s, &seen);
                if (kind <= 0) continue; /* SAB_NONE: no face within R after all; slot reused */
                sweeps += kind == SAB_SWEEP;
                w->pool_of[t][k++] = (uint32_t)i;
            }
        }
        for (size_t j = 0; j < k; j++) w->bt_of[w->pool_of[t][j]] = &w->pool[t][j];
        free(seen.face);
        free(seen.side);
        tm[t] = omp_get_wtime() - w0;
        done[t] = i1 - i0;
    }
    balance_adjust(cut, tm, done, n, nt);
    w->sweeps += sweeps;
    return err ? -1 : 0;
}

static int wall_sa_update(solver *s) {
    vis_begin(s);
    int rc = s->sa.refresh > 0 ? wall_sa_update_by_id(s) : wall_sa_update_compact(s);
    if (rc) log_error("out of memory in the boundary integrals");
    return rc ? rc : vis_mark_cells(s);
}

/* With boundary_refresh > 0 the reused terms are state: /solver/bt (raw bytes, by id), bcx,
 * bcv. */
static int wall_sa_checkpoint(const solver *s, hid_t file) {
    const wall_sa_state *w = &s->sa;
    if (w->refresh <= 0) return 0;
    return h5f_write_u8(file, "solver/bt", (const uint8_t *)w->bt, s->n_ids * sizeof(sab_terms)) ||
           h5f_write_f64(file, "solver/bcx", w->bcx, 3 * s->n_ids) ||
           h5f_write_u8(file, "solver/bcv", w->bcv, s->n_ids);
}

static int wall_sa_restart(solver *s, hid_t f, const char *path) {
    wall_sa_state *w = &s->sa;
    if (w->refresh <= 0) return 0;
    uint8_t *bt = NULL, *bcv = NULL;
    double *bcx = NULL;
    size_t nbt = 0, nbcv = 0, nbcx = 0;
    int rc = h5f_read_u8(f, "solver/bt", &bt, &nbt) || h5f_read_u8(f, "solver/bcv", &bcv, &nbcv) ||
             h5f_read_f64(f, "solver/bcx", &bcx, &nbcx);
    size_t n = s->n_ids;
    if (!rc && (nbt != n * sizeof(sab_terms) || nbcv != n || nbcx != 3 * n)) {
        log_error("%s: /solver/bt: boundary-term state of the wrong size", path);
        rc = -1;
    }
    if (!rc) {
        memcpy(w->bt, bt, nbt);
        memcpy(w->bcv, bcv, n);
        memcpy(w->bcx, bcx, 3 * n * sizeof(double));
    }
    free(bt);
    free(bcv);
    free(bcx);
    return rc;
}

static void wall_sa_stats(const solver *s, char *buf, size_t cap) {
    snprintf(buf, cap, "%ld boundary sweeps", s->sa.sweeps);
}

/* The face's velocity in the integrals' copy (and the boundary set's). Terms reused with
 * boundary_refresh > 0 keep the velocity they were computed with until they are recomputed. */
static void wall_sa_face_velocity(solver *s, size_t f, const double v[3]) {
    for (int a = 0; a < 3; a++) s->sa.sab.fvel[3 * f + a] = s->bnd.vel[3 * f + a] = v[a];
}

const wall_method wall_sa_method = {
    .name = "sa",
    .setup = wall_sa_setup,
    .update = wall_sa_update,
    .checkpoint = wall_sa_checkpoint,
    .restart = wall_sa_restart,
    .stats = wall_sa_stats,
    .face_velocity = wall_sa_face_velocity,
    .release = wall_sa_release,
};
