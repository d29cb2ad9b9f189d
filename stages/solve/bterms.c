/* SA-SPH boundary terms per step (common/sabound.c) for every particle whose cell sees a face.
 *
 * Terms live in a pool indexed by particle id (s->bt[id]; s->bi[i] = id, or -1 where no face is
 * within R, so such particles pay nothing). A particle next to one plane gets its terms from
 * the plane tables every step; terms from a ray sweep (edges, corners, tiled terrain) are kept
 * while the particle stays within refresh * dx of where they were computed (bcx), as
 * notes/sa-sph.md suggests. The pool is part of the checkpoint, so a restart repeats the same
 * refresh decisions bit for bit. */
#include <stdlib.h>

#include "log.h"
#include "solver.h"

int bterms_alloc(solver *s) {
    size_t n = s->ps.n;
    s->bt = calloc(n + 1, sizeof(sab_terms));
    s->bcx = calloc(3 * n + 1, sizeof(double));
    s->bcv = calloc(n + 1, 1);
    if (!s->bt || !s->bcx || !s->bcv) {
        log_error("out of memory for boundary terms of %zu particles", n);
        return -1;
    }
    return 0;
}

int bterms_update(solver *s) {
    size_t n = s->ps.n;
    const sol_grid *g = &s->grid;
    double lim2 = s->refresh * s->dx * s->refresh * s->dx;
    long sweeps = 0;
    int err = 0;
#pragma omp parallel for schedule(static) reduction(+ : sweeps, err)
    for (size_t i = 0; i < n; i++) {
        size_t c = grid_cell_of(&s->grid, s->dim, s->ps.x, i);
        int32_t id = s->ps.id[i];
        s->bi[i] = -1;
        if (g->fstart[c + 1] == g->fstart[c]) {
            s->bcv[id] = 0;
            continue;
        }
        double x0[3] = {s->ps.x[0][i], s->ps.x[1][i], s->dim == 3 ? s->ps.x[2][i] : 0};
        if (s->bcv[id]) {
            const double *xr = s->bcx + 3 * (size_t)id;
            double d2 = (x0[0] - xr[0]) * (x0[0] - xr[0]) + (x0[1] - xr[1]) * (x0[1] - xr[1]) +
                        (x0[2] - xr[2]) * (x0[2] - xr[2]);
            if (d2 < lim2) {
                s->bi[i] = id;
                continue;
            }
        }
        const int32_t *cand = g->fidx + g->fstart[c];
        int ncand = (int)(g->fstart[c + 1] - g->fstart[c]);
        int kind = sab_compute(&s->sab, x0, cand, ncand, &s->bt[id]);
        if (kind < 0) {
            err = 1;
            continue;
        }
        s->bcv[id] = kind == SAB_SWEEP;
        if (kind == SAB_SWEEP) {
            for (int a = 0; a < 3; a++) s->bcx[3 * (size_t)id + a] = x0[a];
            sweeps++;
        }
        if (kind != SAB_NONE) s->bi[i] = id;
    }
    s->sweeps += sweeps;
    if (err) log_error("out of memory in the boundary integrals");
    return err ? -1 : 0;
}
