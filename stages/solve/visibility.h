/* visibility: which candidates of the pair loop a wall hides from a particle.
 *
 * Rule: candidate j is hidden from particle i when i and j lie strictly on opposite sides of
 * the plane of a face and the segment from i to j crosses that plane inside the face. A wall
 * thinner than R = 2h (a dam, a building wall, a baffle of one face) then separates the water on
 * its two sides in the pair sums, as the SA terms already do: their ray sweep counts everything
 * behind the first face a ray meets as solid, so the particle's own side alone is fluid.
 *
 * Only faces that particles within R see from both sides of their plane can hide a pair: if the
 * segment from i to j (|x_i - x_j| < R) crosses face f at p, both are within R of p, so within
 * R of f, one on each side. The boundary method (wall_sa.c) lists those faces each evaluation
 * (vis_seen_note), and the pair loop masks only in the cells whose face lists hold one
 * (vis_mark_cells). A scene where no face is seen from both sides (a tank, a terrain bed) runs
 * the pair loop without a mask, as before; a masked cell with nothing hidden gives the same
 * sums bit for bit (mass and volume times 1). */
#ifndef SPATE_VISIBILITY_H
#define SPATE_VISIBILITY_H

#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>

/* One face for the mask, float32, in coordinates relative to a cell centre: its plane
 * n . p - c (signed distance) and up to four edge half-planes m_k . p - o_k >= 0 inside (unused
 * ones m = 0, o = -1; a 2D segment has two, at its ends). The edges give way by VIS_EDGE_TOL R,
 * so that a segment through a vertex shared by two faces is hidden by both. */
typedef struct {
    float n[3], c;
    float m[4][3], o[4];
} vis_face;

#define VIS_EDGE_TOL 1e-5

/* Visibility state of a solver (solver.h: s->vis). */
typedef struct {
    _Atomic uint32_t *seen;   /* nf x 2: the evaluation at which a particle within R of face f
                                 was last seen on the + (2 f) and the - (2 f + 1) side of its
                                 plane */
    _Atomic uint32_t *listed; /* nf: the evaluation at which f was put in two[] */
    int32_t *two;             /* the faces seen from both sides: two[0 .. ntwo) */
    _Atomic size_t ntwo;
    uint32_t now;             /* the current evaluation (vis_begin counts them from 1) */
    uint8_t *cell;            /* per cell: 1 where the pair loop masks this evaluation */
    size_t *on;               /* those cells: on[0 .. non) */
    size_t non, oncap;
    int maxlist;              /* the longest face list of a cell (the sides' scratch) */
    long masked;              /* evaluations that marked a cell (statistics) */
} sol_vis;

/* Is face f two-sided in the current evaluation? */
static inline int vis_two_sided(const sol_vis *v, int32_t f) {
    return atomic_load_explicit(&v->listed[f], memory_order_relaxed) == v->now;
}

void vis_seen_slow(sol_vis *v, int32_t f, int neg);

/* Notes that a particle within R of face f lies on its plane's + (side > 0) or - (side < 0)
 * side in this evaluation; threads may call it at once. A side already noted costs one load. */
static inline void vis_seen_note(sol_vis *v, int32_t f, int side) {
    if (!side) return;
    int neg = side < 0;
    if (atomic_load_explicit(&v->seen[2 * (size_t)f + neg], memory_order_relaxed) != v->now)
        vis_seen_slow(v, f, neg);
}

/* The mask of particle i (position xi) over n candidates (positions X, Y, Z, relative to the
 * same centre as the faces fc[0 .. nfc)): K[j] = 0 where a face hides candidate j, else 1.
 * Branch-free over the candidates (always inlined into the pair loop's clones). */
static inline __attribute__((always_inline)) void
vis_mask(const vis_face *fc, int nfc, const float xi[3], const float *restrict X,
         const float *restrict Y, const float *restrict Z, size_t n, const int dim,
         float *restrict K) {
    const float x0 = xi[0], y0 = xi[1], z0 = dim == 3 ? xi[2] : 0;
    for (size_t j = 0; j < n; j++) K[j] = 1;
    for (int k = 0; k < nfc; k++) {
        const vis_face *f = fc + k;
        const float nx = f->n[0], ny = f->n[1], nz = dim == 3 ? f->n[2] : 0;
        const float sdi = nx * x0 + ny * y0 + nz * z0 - f->c;
        if (sdi == 0) continue; /* on the plane: no side to hide */
        float e[4], mx[4], my[4], mz[4]; /* the edges' margins at x_i */
        for (int q = 0; q < 4; q++) {
            mx[q] = f->m[q][0];
            my[q] = f->m[q][1];
            mz[q] = dim == 3 ? f->m[q][2] : 0;
            e[q] = mx[q] * x0 + my[q] * y0 + mz[q] * z0 - f->o[q];
        }
#pragma omp simd
        for (size_t j = 0; j < n; j++) {
            float dx = X[j] - x0, dy = Y[j] - y0, dz = dim == 3 ? Z[j] - z0 : 0;
            float dn = nx * dx + ny * dy + nz * dz, sdj = sdi + dn;
            int opp = sdi * sdj < 0;
            float t = sdi / (opp ? -dn : 1); /* the crossing at x_i + t (x_j - x_i) */
            float px = t * dx, py = t * dy, pz = t * dz;
            int in = 1;
            for (int q = 0; q < 4; q++)
                in &= e[q] + mx[q] * px + my[q] * py + mz[q] * pz >= 0;
            K[j] = opp && in ? 0 : K[j];
        }
    }
}

#endif
