/* SA-SPH boundary terms per step (common/sabound.c) for every particle whose cell sees a face.
 *
 * s->bt_of[i] points to particle i's terms, or is NULL where no face is within R, so such
 * particles pay nothing, in time or memory:
 * - boundary_refresh = 0 (the default): terms are recomputed every step into one pool per
 *   thread with one slot per particle near a face this step, so the memory is proportional to
 *   the particles near walls, not to all of them;
 * - boundary_refresh > 0: terms live by particle id (bt[id]), and terms from a ray sweep
 *   (edges, corners, tiled terrain) are kept while the particle stays within refresh * dx of
 *   where they were computed (bcx), as notes/sa-sph.md suggests. A particle next to one plane
 *   gets its terms from the plane tables every step. This pool is part of the checkpoint, so a
 *   restart repeats the same refresh decisions bit for bit.
 * Either way, every particle notes the sides of the near faces' planes it lies on
 * (vis_seen_note), and the cells that hold a face seen from both sides are marked for the pair
 * loop's visibility mask (vis_mark_cells, visibility.h). */
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "log.h"
#include "solver.h"

int bterms_alloc(solver *s) {
    size_t n = s->ps.n;
    s->bt_of = calloc(n + 1, sizeof *s->bt_of);
    s->npool = omp_get_max_threads();
    s->pool = calloc((size_t)s->npool, sizeof *s->pool);
    s->pool_of = calloc((size_t)s->npool, sizeof *s->pool_of);
    s->pool_cap = calloc((size_t)s->npool, sizeof *s->pool_cap);
    int bad = !s->bt_of || !s->pool || !s->pool_of || !s->pool_cap;
    if (s->refresh > 0) {
        s->bt = calloc(n + 1, sizeof(sab_terms));
        s->bcx = calloc(3 * n + 1, sizeof(double));
        s->bcv = calloc(n + 1, 1);
        bad = bad || !s->bt || !s->bcx || !s->bcv;
    }
    if (bad) {
        log_error("out of memory for boundary terms of %zu particles", n);
        return -1;
    }
    return vis_alloc(s);
}

void bterms_free(solver *s) {
    for (int t = 0; t < s->npool; t++) {
        if (s->pool) free(s->pool[t]);
        if (s->pool_of) free(s->pool_of[t]);
    }
    free(s->pool);
    free(s->pool_of);
    free(s->pool_cap);
    free(s->bt_of);
    free(s->bt);
    free(s->bcx);
    free(s->bcv);
    s->pool = NULL;
    s->pool_of = NULL;
    s->pool_cap = NULL;
    s->bt_of = NULL;
    s->bt = NULL;
    s->bcx = NULL;
    s->bcv = NULL;
    s->npool = 0;
    vis_free(s);
}

/* the faces of particle i's cell, or none */
static inline int bterms_faces(const solver *s, size_t i, const int32_t **cand) {
    const sol_grid *g = &s->grid;
    size_t c = grid_cell_of(g, s->dim, s->ps.x, i);
    *cand = g->fidx + g->fstart[c];
    return (int)(g->fstart[c + 1] - g->fstart[c]);
}

/* Room for the near faces of a cell's particle (s->vis.maxlist), the sides' scratch of one
 * thread; 0 or -1. */
static int bterms_seen_alloc(const solver *s, sab_seen *seen) {
    size_t k = (size_t)s->vis.maxlist + 1;
    seen->face = malloc(k * sizeof *seen->face);
    seen->side = malloc(k);
    seen->n = 0;
    return seen->face && seen->side ? 0 : -1;
}

/* the sides seen (sab_compute_seen) noted for the visibility rule */
static inline void bterms_note(solver *s, const sab_seen *seen) {
    for (int k = 0; k < seen->n; k++) vis_seen_note(&s->vis, seen->face[k], seen->side[k]);
}

/* boundary_refresh > 0: terms by id, swept ones reused near where they were computed */
static int bterms_update_by_id(solver *s) {
    size_t n = s->ps.n;
    double lim2 = s->refresh * s->dx * s->refresh * s->dx;
    long sweeps = 0;
    int err = 0;
#pragma omp parallel reduction(+ : sweeps, err)
    {
        sab_seen seen;
        if (bterms_seen_alloc(s, &seen)) err = 1;
#pragma omp for schedule(static)
        for (size_t i = 0; i < n; i++) {
            const int32_t *cand;
            int ncand = bterms_faces(s, i, &cand);
            int32_t id = s->ps.id[i];
            s->bt_of[i] = NULL;
            if (ncand == 0) {
                s->bcv[id] = 0;
                continue;
            }
            if (err) continue;
            double x0[3] = {s->ps.x[0][i], s->ps.x[1][i], s->dim == 3 ? s->ps.x[2][i] : 0};
            if (s->bcv[id]) {
                const double *xr = s->bcx + 3 * (size_t)id;
                double d2 = (x0[0] - xr[0]) * (x0[0] - xr[0]) + (x0[1] - xr[1]) * (x0[1] - xr[1]) +
                            (x0[2] - xr[2]) * (x0[2] - xr[2]);
                if (d2 < lim2) {
                    s->bt_of[i] = &s->bt[id];
                    if (sab_near_seen(&s->sab, x0, cand, ncand, &seen)) err = 1;
                    else bterms_note(s, &seen);
                    continue;
                }
            }
            int kind = sab_compute_seen(&s->sab, x0, cand, ncand, &s->bt[id], &seen);
            if (kind < 0) {
                err = 1;
                continue;
            }
            bterms_note(s, &seen);
            s->bcv[id] = kind == SAB_SWEEP;
            if (kind == SAB_SWEEP) {
                for (int a = 0; a < 3; a++) s->bcx[3 * (size_t)id + a] = x0[a];
                sweeps++;
            }
            if (kind != SAB_NONE) s->bt_of[i] = &s->bt[id];
        }
        free(seen.face);
        free(seen.side);
    }
    s->sweeps += sweeps;
    return err ? -1 : 0;
}

/* Room in thread t's pool for k + 1 terms (grown by an eighth when full: the near count drifts
 * slowly); 0 or -1 when out of memory. */
static int bterms_pool_room(solver *s, int t, size_t k) {
    if (k < s->pool_cap[t]) return 0;
    size_t cap = k + k / 8 + 16;
    sab_terms *p = realloc(s->pool[t], cap * sizeof(sab_terms));
    if (p) s->pool[t] = p;
    uint32_t *q = realloc(s->pool_of[t], cap * sizeof(uint32_t));
    if (q) s->pool_of[t] = q;
    if (!p || !q) return -1;
    s->pool_cap[t] = cap;
    return 0;
}

/* the first of the cells with faces (fcell) whose particles reach past particle i */
static size_t bterms_first_fcell(const sol_grid *g, size_t i) {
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
static int bterms_update_compact(solver *s) {
    size_t n = s->ps.n;
    const sol_grid *g = &s->grid;
    long sweeps = 0;
    int err = 0;
    /* the particles near walls come in runs (the bed rows sort first): cut by measured time */
    int nt = s->npool < sol_threads() ? s->npool : sol_threads();
    double *cut = sol_cuts(s, SOL_BAL_BTERMS, nt), tm[SOL_MAX_THREADS] = {0};
    size_t done[SOL_MAX_THREADS] = {0};
    if (!cut) return -1;
#pragma omp parallel num_threads(nt) reduction(+ : sweeps, err)
    {
        int t = omp_get_thread_num();
        double w0 = omp_get_wtime();
        size_t i0, i1, k = 0;
        sab_seen seen;
        if (bterms_seen_alloc(s, &seen)) err = 1;
        sol_cut_range(cut, nt, n, &i0, &i1);
        memset(s->bt_of + i0, 0, (i1 - i0) * sizeof *s->bt_of);
        for (size_t q = bterms_first_fcell(g, i0); !err && q < g->nfcell; q++) {
            size_t c = g->fcell[q];
            if (g->start[c] >= i1) break;
            const int32_t *cand = g->fidx + g->fstart[c];
            int ncand = (int)(g->fstart[c + 1] - g->fstart[c]);
            size_t a = g->start[c] > i0 ? g->start[c] : i0;
            size_t b = g->start[c + 1] < i1 ? g->start[c + 1] : i1;
            for (size_t i = a; i < b; i++) {
                if (bterms_pool_room(s, t, k)) { /* room for this particle's terms first */
                    err = 1;
                    break;
                }
                double x0[3] = {s->ps.x[0][i], s->ps.x[1][i], s->dim == 3 ? s->ps.x[2][i] : 0};
                int kind = sab_compute_seen(&s->sab, x0, cand, ncand, &s->pool[t][k], &seen);
                if (kind < 0) err = 1;
                else bterms_note(s, &seen);
                if (kind <= 0) continue; /* SAB_NONE: no face within R after all; slot reused */
                sweeps += kind == SAB_SWEEP;
                s->pool_of[t][k++] = (uint32_t)i;
            }
        }
        for (size_t j = 0; j < k; j++) s->bt_of[s->pool_of[t][j]] = &s->pool[t][j];
        free(seen.face);
        free(seen.side);
        tm[t] = omp_get_wtime() - w0;
        done[t] = i1 - i0;
    }
    sol_rebalance(cut, tm, done, n, nt);
    s->sweeps += sweeps;
    return err ? -1 : 0;
}

int bterms_update(solver *s) {
    vis_begin(s);
    int rc = s->refresh > 0 ? bterms_update_by_id(s) : bterms_update_compact(s);
    if (rc) log_error("out of memory in the boundary integrals");
    return rc ? rc : vis_mark_cells(s);
}
