/* sab: semi-analytic (SA-SPH) boundary integrals over the part V' of a particle's kernel support
 * that lies outside the fluid (SPHERA eqs. 2.2-2.7; docs/notes/sa-sph.md).
 *
 * V' is found for any arrangement of faces: the support is swept by a fixed set of rays from
 * the particle; along each ray everything beyond the first face it meets is outside the fluid,
 * and the radial integral over [t_first, R] is a difference of tabulated primitives
 * G(t) = int_t^R f(s) s^(d-1) ds. A region behind two walls (a corner) is therefore counted once,
 * a bed tiled with many faces (rays through shared edges included) gives the same result as one
 * plane, and solids that touch (an obstacle standing on the bed) need no hole in the bed. What
 * lies behind a solid thinner than R is counted as solid too. Every ray interval is attributed
 * to the face through which the ray left the fluid, oriented towards the particle; that face's
 * slip condition and velocity apply to it.
 *
 * The sweep is needed only where faces shadow one another. Where a single face covers the
 * whole chord of the support (most near-wall particles), the integrals come from 1D tables in
 * the wall distance d. Where the near faces are apart (no face shadows another except along
 * a common line, and each face's counted part is its chord disc cut by at most one line: a
 * box's inside along an edge, an obstacle's foot or top edge, a slot), each face's own
 * integrals are added up: the plane tables, or 2D edge tables in the line's distance and
 * angle from the particle (sab_faces_apart in sabound.c states the rule). Those
 * are exact integrals up to their interpolation (0.1 % of a term's scale), where the default
 * sweep's quadrature is off by up to 4 % near an edge in 3D; tiled surfaces take the plane
 * tables under the tolerance described at SAB_TILE_DEV.
 *
 * Terms (x0 the particle, r = x - x0, s = |r|, e = r/s, grad W = W'(s) e points towards x0):
 *   gamma = int W dV                       missing kernel mass (Shepard completion)
 *   gv    = int grad W dV                  pressure term 2 p0/rho0 gv (eq. 2.7)
 *   mg    = int W'(s) s e(x)e dV           hydrostatic extrapolation (eqs. 2.3-2.4): a += mg . g
 *   pm    = int W r dV                     first moment: smoothing of a hydrostatic pressure
 *   q     = sum over intervals n (n . gv_k), qw = sum (n . u_w)(n . gv_k)   continuity (eq. 2.6):
 *           drho/dt += 2 rho0 (qw - u0 . q)
 *   no-slip:  lno = sum int W'/s dV, lnow = sum lno_k u_w
 *   free-slip: lfn = sum (int W'/s dV) n(x)n, lfnw = sum (...) n (n . u_w)
 *   all faces: lan, lanw as lfn, lfnw over every interval (artificial viscosity, normal part).
 * Symmetric tensors are stored xx yy zz xy xz yz. */
#ifndef SPATE_SABOUND_H
#define SPATE_SABOUND_H

#include <stddef.h>
#include <stdint.h>

#include "boundary.h"
#include "kernel.h"

typedef struct {
    double gamma;
    double gv[3], mg[6], pm[3];
    double q[3], qw;
    double lno, lnow[3];
    double lfn[6], lfnw[3];
    double lan[6], lanw[3];
    double dmin;            /* distance to the nearest face (m) */
    double nmin[3];         /* unit normal of the nearest face, towards the particle */
    int32_t fmin;           /* nearest face index */
} sab_terms;

typedef struct {
    int dim;
    kern k;
    int nray;               /* rays of the sweep */
    double *dir;            /* nray x 3 unit directions */
    double *wt;             /* nray solid-angle weights (sum 2 pi in 2D, 4 pi in 3D) */
    double *rdir[3];        /* the directions by component (the vector sweep's loads) */
    int ntab;               /* samples of the radial primitives on [0, R] */
    double dtab;
    double *gw, *gd, *gm, *gl, *gp; /* int_t^R of W, W', W' s, W'/s, W s  (times s^(d-1)) */
    double *g5;             /* the same five interleaved, (ntab + 1) x 5 */
    int nplane;             /* samples of the plane tables on [0, R] */
    double dplane;
    double *pg, *pf, *pma, *pmb, *pl, *ppm; /* plane: gamma, F, n.mg.n, t.mg.t, lambda, n.pm */
    double *et;             /* edge tables: (d, u) grid x 10 terms (sab_edge_lookup) */
    /* faces in a ready-to-use form, filled by sab_set_faces */
    size_t nf;
    double *fv;             /* nf x 4 x 3 vertex coordinates (unused slots repeat) */
    int *fnv;               /* vertices per face */
    double *fn;             /* nf x 3 unit normal (arbitrary orientation) */
    double *fs;             /* nf x 4 bounding sphere: centre of the vertices, radius^2 */
    double *fe;             /* 3D: nf x 4 edges x (m[3], off): m the unit in-plane normal of
                             * the edge towards the face's inside, m . p - off >= 0 inside */
    double ring[2 * 16];    /* cos, sin of the tiled-surface test's 16 sample angles */
    double *fvel;           /* nf x 3 */
    uint8_t *fslip;
} sab_ctx;

/* out = m v for a symmetric tensor m stored xx yy zz xy xz yz */
static inline void sab_sym_mul(const double m[6], const double v[3], double out[3]) {
    out[0] = m[0] * v[0] + m[3] * v[1] + m[4] * v[2];
    out[1] = m[3] * v[0] + m[1] * v[1] + m[5] * v[2];
    out[2] = m[4] * v[0] + m[5] * v[1] + m[2] * v[2];
}

/* Builds the ray set and the tables for a kernel. nray_hint = 0 selects the default resolution
 * (2D: 96 rays; 3D: 16 x 32). Returns 0 or -1 (allocation). */
int sab_init(sab_ctx *c, const kern *k, int nray_hint);
void sab_free(sab_ctx *c);

/* Copies the faces of a boundary set (degenerate faces are an error, returns -1). */
int sab_set_faces(sab_ctx *c, const boundary_set *b);

/* The point cp of face f closest to x: the foot of x on the face's plane when it lies inside
 * the face, else the closest point of the face's edges (a segment's ends in 2D). */
void sab_face_closest(const sab_ctx *c, size_t f, const double x[3], double cp[3]);

/* Distance from x to face f and the closest point's unit normal oriented towards x. */
double sab_face_distance(const sab_ctx *c, size_t f, const double x[3], double n_out[3]);

enum { SAB_NONE = 0, SAB_PLANE = 1, SAB_SWEEP = 2 };

/* Computes the terms for a particle at x0 seeing the candidate faces cand[0..ncand).
 * Returns SAB_NONE (no face within R, terms zeroed), SAB_PLANE (from the plane or edge tables:
 * cheap), SAB_SWEEP (ray sweep: worth caching while the particle moves little), or -1 when out
 * of memory. */
int sab_compute(const sab_ctx *c, const double x0[3], const int32_t *cand, int ncand,
                sab_terms *t);

/* The near faces a particle sees and the side of each one's plane it is on, for the pair
 * loop's visibility rule (stages/solve/interact.c): face[k] a face within R of x0, side[k] +1
 * where (x0 - v0) . n > 0 (v0 the face's first vertex, n its stored normal sab_ctx.fn), -1
 * where < 0, 0 on the plane. The caller's arrays hold ncand entries; n is set. */
typedef struct {
    int32_t *face;
    int8_t *side;
    int n;
} sab_seen;

/* sab_compute, also listing in seen (NULL: not) the near faces and their sides. */
int sab_compute_seen(const sab_ctx *c, const double x0[3], const int32_t *cand, int ncand,
                     sab_terms *t, sab_seen *seen);

/* Only the near faces and their sides, as sab_compute_seen lists them (terms kept elsewhere);
 * 0, or -1 when out of memory. */
int sab_near_seen(const sab_ctx *c, const double x0[3], const int32_t *cand, int ncand,
                  sab_seen *seen);

/* The same by the ray sweep only (no plane fast path): for tests. */
int sab_compute_rays(const sab_ctx *c, const double x0[3], const int32_t *cand, int ncand,
                     sab_terms *t);

/* Does the straight move from a to b cross face f? If so returns 1 and the crossing fraction. */
int sab_segment_crosses(const sab_ctx *c, size_t f, const double a[3], const double b[3],
                        double *frac);

#endif
