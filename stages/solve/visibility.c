/* The pair loop's wall visibility: the faces seen from both sides this evaluation, the cells
 * where the pair loop masks, and their faces in the mask's form (visibility.h states the rule;
 * interact.c applies the mask). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "log.h"
#include "solver.h"

int vis_alloc(solver *s) {
    sol_vis *v = &s->vis;
    const cells_grid *g = &s->grid;
    size_t nf = s->bnd.nf;
    memset(v, 0, sizeof *v);
    v->seen = calloc(2 * nf + 1, sizeof *v->seen);
    v->listed = calloc(nf + 1, sizeof *v->listed);
    v->two = calloc(nf + 1, sizeof *v->two);
    v->cell = calloc(g->ncell + 1, 1);
    if (!v->seen || !v->listed || !v->two || !v->cell) {
        log_error("out of memory for the wall visibility of %zu faces", nf);
        return -1;
    }
    for (size_t q = 0; q < g->nfcell; q++) {
        size_t c = g->fcell[q];
        int k = (int)(g->fstart[c + 1] - g->fstart[c]);
        v->maxlist = k > v->maxlist ? k : v->maxlist;
    }
    return 0;
}

void vis_free(solver *s) {
    sol_vis *v = &s->vis;
    free(v->seen);
    free(v->listed);
    free(v->two);
    free(v->cell);
    free(v->on);
    memset(v, 0, sizeof *v);
}

void vis_begin(solver *s) {
    s->vis.now++;
    atomic_store_explicit(&s->vis.ntwo, 0, memory_order_relaxed);
}

/* The side's first note in this evaluation: sequentially consistent, so that of two threads
 * noting the two sides at once at least one sees the other's, and the face is listed once. */
void vis_seen_slow(sol_vis *v, int32_t f, int neg) {
    atomic_store(&v->seen[2 * (size_t)f + neg], v->now);
    if (atomic_load(&v->seen[2 * (size_t)f + !neg]) == v->now &&
        atomic_exchange(&v->listed[f], v->now) != v->now)
        v->two[atomic_fetch_add(&v->ntwo, 1)] = f;
}

/* Room for one more marked cell; 0 or -1. */
static int vis_on_room(sol_vis *v) {
    if (v->non < v->oncap) return 0;
    size_t cap = v->oncap ? 2 * v->oncap : 64;
    size_t *p = realloc(v->on, cap * sizeof *p);
    if (!p) return -1;
    v->on = p;
    v->oncap = cap;
    return 0;
}

int vis_mark_cells(solver *s) {
    sol_vis *v = &s->vis;
    cells_grid *g = &s->grid;
    for (size_t k = 0; k < v->non; k++) v->cell[v->on[k]] = 0;
    v->non = 0;
    size_t ntwo = atomic_load(&v->ntwo);
    for (size_t q = 0; q < ntwo; q++) {
        int lo[3], hi[3];
        if (!cells_face_cells(s, (size_t)v->two[q], lo, hi)) continue;
        for (int k = lo[2]; k <= hi[2]; k++)
            for (int j = lo[1]; j <= hi[1]; j++)
                for (int i = lo[0]; i <= hi[0]; i++) {
                    size_t c = ((size_t)k * g->n[1] + j) * g->n[0] + i;
                    if (v->cell[c]) continue;
                    if (vis_on_room(v)) {
                        log_error("out of memory marking the cells behind thin walls");
                        return -1;
                    }
                    v->cell[c] = 1;
                    v->on[v->non++] = c;
                }
    }
    v->masked += v->non > 0;
    return 0;
}

/* Face f in the mask's form, relative to xc (visibility.h, vis_face). */
static void vis_face_load(const solver *s, size_t f, const double xc[3], vis_face *o) {
    const sab_ctx *sc = &s->sa.sab;
    const double *v = sc->fv + 12 * f, *n = sc->fn + 3 * f;
    double tol = VIS_EDGE_TOL * s->par.R, c = 0;
    for (int a = 0; a < 3; a++) {
        o->n[a] = (float)n[a];
        c += n[a] * (v[a] - xc[a]);
    }
    o->c = (float)c;
    for (int q = 0; q < 4; q++) {
        double m[3] = {0, 0, 0}, off = -1;
        if (s->par.dim == 2 && q < 2) { /* the segment's ends, as edges along it */
            const double *p = v + 3 * q;
            double e[2] = {v[3] - v[0], v[4] - v[1]}, l = hypot(e[0], e[1]);
            double sg = q == 0 ? 1 / l : -1 / l;
            m[0] = sg * e[0];
            m[1] = sg * e[1];
            off = m[0] * (p[0] - xc[0]) + m[1] * (p[1] - xc[1]) - tol;
        } else if (s->par.dim == 3 && q < sc->fnv[f]) {
            const double *fe = sc->fe + 16 * f + 4 * q;
            memcpy(m, fe, sizeof m);
            off = fe[3] - (m[0] * xc[0] + m[1] * xc[1] + m[2] * xc[2]) - tol;
        }
        for (int a = 0; a < 3; a++) o->m[q][a] = (float)m[a];
        o->o[q] = (float)off;
    }
}

int vis_cell_faces(const solver *s, size_t c, const double xc[3], vis_face *out) {
    const cells_grid *g = &s->grid;
    int k = 0;
    for (uint32_t q = g->fstart[c]; q < g->fstart[c + 1]; q++)
        if (vis_two_sided(&s->vis, g->fidx[q])) vis_face_load(s, (size_t)g->fidx[q], xc, out + k++);
    return k;
}
