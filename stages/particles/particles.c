/* spate-particles: lattice generation, walls to faces, validation and writing (see particles.h). */
#include "particles.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "log.h"

#define TANK_TOL 1e-9 /* m: tolerance of the block-inside-tank tests */

static const char pb_axis[3] = {'x', 'y', 'z'};

/* ---------------------------------------------------------------- small vector helpers */

static void v_sub(const double a[3], const double b[3], double r[3]) {
    for (int i = 0; i < 3; i++) r[i] = a[i] - b[i];
}
static void v_cross(const double a[3], const double b[3], double r[3]) {
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
}
static double v_dot(const double a[3], const double b[3]) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
static double v_norm(const double a[3]) { return sqrt(v_dot(a, a)); }

/* ---------------------------------------------------------------- walls */

/* Lazily numbered corner vertices of a box wall. */
typedef struct {
    boundary_set *b;
    int idx[8];
    double corner[8][3];
} corners;

static int corner_vertex(corners *k, int i) {
    if (k->idx[i] < 0) k->idx[i] = boundary_add_vertex(k->b, k->corner[i][0], k->corner[i][1], k->corner[i][2]);
    return k->idx[i];
}

static int add_face(boundary_set *b, const case_wall *w, int group, const int32_t *idx, int nvf) {
    int slip = w->slip == CASE_SLIP_NO ? 1 : 0;
    return boundary_add_face(b, idx, nvf, slip, w->velocity, group) < 0 ? -1 : 0;
}

static int wall_polyline(const case_t *c, const case_wall *w, int group, boundary_set *b) {
    int np = w->ncoords / 2;
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (int i = 0; i < np; i++)
        for (int a = 0; a < 2; a++) {
            double v = w->coords[2 * i + a];
            if (v < lo[a]) lo[a] = v;
            if (v > hi[a]) hi[a] = v;
        }
    double size = hypot(hi[0] - lo[0], hi[1] - lo[1]);
    int closed = np > 2 && w->coords[0] == w->coords[2 * (np - 1)] &&
                 w->coords[1] == w->coords[2 * (np - 1) + 1];
    int first = -1, prev = -1;
    for (int i = 0; i < np; i++) {
        const double *p = w->coords + 2 * i;
        if (i > 0) {
            const double *q = p - 2;
            if (!(hypot(p[0] - q[0], p[1] - q[1]) > 1e-9 * size)) {
                log_error("%s:%d: [wall:%s] polyline: zero-length segment from point %d to %d "
                          "(%g %g)",
                          c->path, w->line, w->name, i, i + 1, p[0], p[1]);
                return -1;
            }
        }
        int v = (closed && i == np - 1) ? first : boundary_add_vertex(b, p[0], p[1], 0);
        if (v < 0) return -1;
        if (i == 0) first = v;
        if (prev >= 0) {
            int32_t idx[2] = {prev, v};
            if (add_face(b, w, group, idx, 2) < 0) return -1;
        }
        prev = v;
    }
    return 0;
}

static int wall_box(const case_t *c, const case_wall *w, int group, boundary_set *b) {
    corners k;
    k.b = b;
    for (int i = 0; i < 8; i++) {
        k.idx[i] = -1;
        for (int a = 0; a < 3; a++) k.corner[i][a] = (i >> a) & 1 ? w->box_hi[a] : w->box_lo[a];
    }
    /* sides by open flag; corner i has bit a set when at hi on axis a */
    static const struct {
        int flag;
        int v2[2];
        int v3[4];
    } sides[6] = {
        {CASE_OPEN_XMIN, {2, 0}, {0, 4, 6, 2}}, {CASE_OPEN_XMAX, {1, 3}, {1, 3, 7, 5}},
        {CASE_OPEN_YMIN, {0, 1}, {0, 1, 5, 4}}, {CASE_OPEN_YMAX, {3, 2}, {2, 6, 7, 3}},
        {CASE_OPEN_ZMIN, {0, 0}, {0, 2, 3, 1}}, {CASE_OPEN_ZMAX, {0, 0}, {4, 5, 7, 6}},
    };
    int nsides = c->dim == 2 ? 4 : 6, made = 0;
    for (int s = 0; s < nsides; s++) {
        if (w->open & sides[s].flag) continue;
        int nvf = c->dim == 2 ? 2 : 4;
        const int *ci = c->dim == 2 ? sides[s].v2 : sides[s].v3;
        int32_t idx[4];
        for (int j = 0; j < nvf; j++) {
            int v = corner_vertex(&k, ci[j]);
            if (v < 0) return -1;
            idx[j] = v;
        }
        if (add_face(b, w, group, idx, nvf) < 0) return -1;
        made++;
    }
    if (!made) {
        log_error("%s:%d: [wall:%s] open: every side of the box is open; the wall has no faces",
                  c->path, w->line, w->name);
        return -1;
    }
    return 0;
}

static int wall_face(const case_t *c, const case_wall *w, int group, boundary_set *b) {
    int nv = w->ncoords / 3;
    const double *v[4];
    for (int i = 0; i < nv; i++) v[i] = w->coords + 3 * i;
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int i = 0; i < nv; i++)
        for (int a = 0; a < 3; a++) {
            if (v[i][a] < lo[a]) lo[a] = v[i][a];
            if (v[i][a] > hi[a]) hi[a] = v[i][a];
        }
    double diag[3];
    v_sub(hi, lo, diag);
    double size = v_norm(diag);
    double e1[3], e2[3], n[3];
    v_sub(v[1], v[0], e1);
    v_sub(v[2], v[0], e2);
    v_cross(e1, e2, n);
    double nn = v_norm(n);
    if (!(size > 0) || !(nn > 1e-9 * size * size)) {
        log_error("%s:%d: [wall:%s] face: the first three vertices are collinear (degenerate face)",
                  c->path, w->line, w->name);
        return -1;
    }
    if (nv == 4) {
        double d[3];
        v_sub(v[3], v[0], d);
        double dist = fabs(v_dot(d, n)) / nn;
        if (dist > 1e-9 * size) {
            log_error("%s:%d: [wall:%s] face: the 4th vertex (%g %g %g) is %g m off the plane of "
                      "the first three; a face must be planar",
                      c->path, w->line, w->name, v[3][0], v[3][1], v[3][2], dist);
            return -1;
        }
        for (int i = 0; i < 4; i++) {
            double a[3], bb[3], t[3];
            v_sub(v[(i + 1) % 4], v[i], a);
            v_sub(v[(i + 2) % 4], v[(i + 1) % 4], bb);
            v_cross(a, bb, t);
            if (!(v_dot(t, n) > 1e-12 * size * size * nn)) {
                log_error("%s:%d: [wall:%s] face: the quad is not convex (or its vertices are not in "
                          "order around it) at vertex %d",
                          c->path, w->line, w->name, (i + 1) % 4 + 1);
                return -1;
            }
        }
    }
    int32_t idx[4];
    for (int i = 0; i < nv; i++) {
        int k = boundary_add_vertex(b, v[i][0], v[i][1], v[i][2]);
        if (k < 0) return -1;
        idx[i] = k;
    }
    return add_face(b, w, group, idx, nv);
}

/* ---------------------------------------------------------------- block vs walls */

/* Segment p0-p1 (2D) against the closed box [lo, hi]: 1 when they share a point. */
static int seg_box(const double *p0, const double *p1, const double lo[2], const double hi[2]) {
    double t0 = 0, t1 = 1;
    for (int a = 0; a < 2; a++) {
        double d = p1[a] - p0[a];
        if (d == 0) {
            if (p0[a] < lo[a] || p0[a] > hi[a]) return 0;
            continue;
        }
        double ta = (lo[a] - p0[a]) / d, tb = (hi[a] - p0[a]) / d;
        if (ta > tb) {
            double s = ta;
            ta = tb;
            tb = s;
        }
        if (ta > t0) t0 = ta;
        if (tb < t1) t1 = tb;
        if (t0 > t1) return 0;
    }
    return 1;
}

/* Separating-axis test of triangle (v0, v1, v2) against the box of centre bc and half sizes hs
 * (Akenine-Moller); 1 when they overlap (touching counts). */
static int tri_box(const double bc[3], const double hs[3], const double *a, const double *b,
                   const double *c) {
    double v[3][3], e[3][3];
    for (int i = 0; i < 3; i++) {
        v[0][i] = a[i] - bc[i];
        v[1][i] = b[i] - bc[i];
        v[2][i] = c[i] - bc[i];
    }
    for (int k = 0; k < 3; k++) v_sub(v[(k + 1) % 3], v[k], e[k]);
    /* 9 axes: edge x unit axis */
    for (int k = 0; k < 3; k++)
        for (int ax = 0; ax < 3; ax++) {
            double u[3] = {0, 0, 0}, axis[3];
            u[ax] = 1;
            v_cross(e[k], u, axis);
            double p0 = v_dot(v[0], axis), p1 = v_dot(v[1], axis), p2 = v_dot(v[2], axis);
            double mn = fmin(p0, fmin(p1, p2)), mx = fmax(p0, fmax(p1, p2));
            double r = hs[0] * fabs(axis[0]) + hs[1] * fabs(axis[1]) + hs[2] * fabs(axis[2]);
            if (mn > r || mx < -r) return 0;
        }
    /* 3 box face normals */
    for (int ax = 0; ax < 3; ax++) {
        double mn = fmin(v[0][ax], fmin(v[1][ax], v[2][ax]));
        double mx = fmax(v[0][ax], fmax(v[1][ax], v[2][ax]));
        if (mn > hs[ax] || mx < -hs[ax]) return 0;
    }
    /* triangle plane */
    double n[3];
    v_cross(e[0], e[1], n);
    double d = v_dot(n, v[0]);
    double r = hs[0] * fabs(n[0]) + hs[1] * fabs(n[1]) + hs[2] * fabs(n[2]);
    if (fabs(d) > r) return 0;
    return 1;
}

/* Does face f of b cut the interior of the block (box shrunk by TANK_TOL)? */
static int face_cuts_block(const boundary_set *b, size_t f, const case_block *k) {
    const int32_t *row = b->face + 4 * f;
    double lo[3], hi[3];
    for (int a = 0; a < 3; a++) {
        lo[a] = k->lo[a] + TANK_TOL;
        hi[a] = k->hi[a] - TANK_TOL;
        if (hi[a] < lo[a]) lo[a] = hi[a] = 0.5 * (k->lo[a] + k->hi[a]);
    }
    if (b->dim == 2) return seg_box(b->vert + 3 * row[0], b->vert + 3 * row[1], lo, hi);
    double bc[3], hs[3];
    for (int a = 0; a < 3; a++) {
        bc[a] = 0.5 * (lo[a] + hi[a]);
        hs[a] = 0.5 * (hi[a] - lo[a]);
    }
    const double *p[4];
    int nvf = row[3] < 0 ? 3 : 4;
    for (int i = 0; i < nvf; i++) p[i] = b->vert + 3 * row[i];
    if (tri_box(bc, hs, p[0], p[1], p[2])) return 1;
    return nvf == 4 && tri_box(bc, hs, p[0], p[2], p[3]);
}

static int check_block_in_tank(const case_t *c, const case_block *k, const boundary_set *b) {
    int d = c->dim;
    if (b->nv > 0) {
        double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
        for (size_t i = 0; i < b->nv; i++)
            for (int a = 0; a < d; a++) {
                double v = b->vert[3 * i + a];
                if (v < lo[a]) lo[a] = v;
                if (v > hi[a]) hi[a] = v;
            }
        for (int a = 0; a < d; a++) {
            if (c->periodic[a]) continue;
            if (k->lo[a] < lo[a] - TANK_TOL || k->hi[a] > hi[a] + TANK_TOL) {
                log_error("%s:%d: [block:%s] box: water block outside the tank: %c from %g to %g m, "
                          "but the walls span %c from %g to %g m",
                          c->path, k->line, k->name, pb_axis[a], k->lo[a], k->hi[a], pb_axis[a],
                          lo[a], hi[a]);
                return -1;
            }
        }
    }
    for (int a = 0; a < d; a++) {
        if (c->periodic[a] && (k->lo[a] < c->periodic_lo[a] - TANK_TOL ||
                               k->hi[a] > c->periodic_hi[a] + TANK_TOL)) {
            log_error("%s:%d: [block:%s] box: water block outside the tank: %c from %g to %g m, "
                      "but periodic_%c spans %g to %g m",
                      c->path, k->line, k->name, pb_axis[a], k->lo[a], k->hi[a], pb_axis[a],
                      c->periodic_lo[a], c->periodic_hi[a]);
            return -1;
        }
        if (c->has_box &&
            (k->lo[a] < c->box_lo[a] - TANK_TOL || k->hi[a] > c->box_hi[a] + TANK_TOL)) {
            log_error("%s:%d: [block:%s] box: water block outside the tank: %c from %g to %g m, "
                      "but the [domain] box spans %g to %g m",
                      c->path, k->line, k->name, pb_axis[a], k->lo[a], k->hi[a], c->box_lo[a],
                      c->box_hi[a]);
            return -1;
        }
    }
    for (size_t f = 0; f < b->nf; f++)
        if (face_cuts_block(b, f, k)) {
            const case_wall *w = &c->walls[b->group[f]];
            log_error("%s:%d: [block:%s] box: water block outside the tank: wall [wall:%s] (line "
                      "%d) cuts through it",
                      c->path, k->line, k->name, w->name, w->line);
            return -1;
        }
    return 0;
}

/* ---------------------------------------------------------------- lattice */

static int in_box(const double p[3], const double lo[3], const double hi[3], int d) {
    for (int a = 0; a < d; a++)
        if (p[a] < lo[a] || p[a] > hi[a]) return 0;
    return 1;
}

void particles_hydrostatic(const case_t *c, double c0, double depth, double gv, double *p,
                           double *rho) {
    double pr = c->rho0 * gv * depth;
    if (pr < 0) pr = 0;
    double B = c0 * c0 * c->rho0 / 7;
    *p = pr;
    *rho = c->eos == CASE_EOS_TAIT ? c->rho0 * pow(1 + pr / B, 1.0 / 7) : c->rho0 + pr / (c0 * c0);
}

/* lattice point i (linear index) of a block with counts n[] */
static void lattice_point(const case_block *k, const long n[3], int d, double dx, size_t i,
                          double p[3]) {
    long ix = (long)(i % (size_t)n[0]);
    size_t rest = i / (size_t)n[0];
    long iy = (long)(rest % (size_t)n[1]);
    long iz = d == 3 ? (long)(rest / (size_t)n[1]) : 0;
    p[0] = k->lo[0] + (ix + 0.5) * dx;
    p[1] = k->lo[1] + (iy + 0.5) * dx;
    p[2] = d == 3 ? k->lo[2] + (iz + 0.5) * dx : 0;
}

/* points of block bi that no earlier block holds */
static int keep_point(const case_t *c, int bi, const double p[3]) {
    for (int j = 0; j < bi; j++)
        if (in_box(p, c->blocks[j].lo, c->blocks[j].hi, c->dim)) return 0;
    return 1;
}

/* The solver's memory per particle (PARTICLES_SOLVER_BYTES) is the maximum resident set of a 3D
 * lab case at 8,000 and 512,000 particles: about 290 bytes each beyond the fixed part. */
int particles_fit(const case_t *c, const char *what, double count) {
    double phys = (double)sysconf(_SC_PHYS_PAGES) * (double)sysconf(_SC_PAGESIZE);
    double need = count * PARTICLES_SOLVER_BYTES;
    if (count > (double)INT32_MAX) {
        log_error("%s: %s make about %.3g particles at dx = %g m, more than the particle ids can "
                  "number (%d): a larger dx, or check the water",
                  c->path, what, count, c->dx, INT32_MAX);
        return -1;
    }
    if (phys > 0 && need > phys) {
        log_error("%s: %s make about %.3g particles at dx = %g m, for which the solver needs "
                  "about %.3g GB, more than this machine's %.3g GB: a larger dx, or check the water",
                  c->path, what, count, c->dx, need / 1e9, phys / 1e9);
        return -1;
    }
    return 0;
}

int particles_build(const case_t *c, part_set *ps, boundary_set *b) {
    memset(ps, 0, sizeof *ps);
    boundary_init(b, c->dim);
    int d = c->dim, vert = case_vertical(c);
    double dx = c->dx;
    long (*counts)[3] = NULL;
    size_t *nkeep = NULL;
    if (d != 2 && d != 3) {
        log_error("%s: [domain] dim: must be 2 or 3, got %d", c->path, d);
        goto fail;
    }
    if (!(dx > 0)) {
        log_error("%s: [domain] dx: must be > 0, got %g", c->path, dx);
        goto fail;
    }
    if (c->nblocks == 0) {
        log_error("%s: no [block:NAME] section: there is no water to fill with particles",
                  c->path);
        goto fail;
    }
    if (c->nwalls == 0) {
        int all_periodic = 1;
        for (int a = 0; a < d; a++) all_periodic &= c->periodic[a] != 0;
        if (!all_periodic && !c->has_box) {
            log_error("%s: no [wall:NAME] section: give walls, a [domain] box, or make every axis "
                      "periodic",
                      c->path);
            goto fail;
        }
    }
    double c0 = case_sound_speed(c);
    if (c0 < 0) goto fail;

    /* walls */
    for (int i = 0; i < c->nwalls; i++) {
        const case_wall *w = &c->walls[i];
        int rc;
        if (w->shape == CASE_WALL_POLYLINE) {
            if (d != 2) {
                log_error("%s:%d: [wall:%s] polyline: only in 2D", c->path, w->line, w->name);
                goto fail;
            }
            rc = wall_polyline(c, w, i, b);
        } else if (w->shape == CASE_WALL_BOX) {
            rc = wall_box(c, w, i, b);
        } else if (w->shape == CASE_WALL_FACE) {
            if (d != 3) {
                log_error("%s:%d: [wall:%s] face: only in 3D", c->path, w->line, w->name);
                goto fail;
            }
            rc = wall_face(c, w, i, b);
        } else {
            log_error("%s:%d: [wall:%s]: no shape", c->path, w->line, w->name);
            goto fail;
        }
        if (rc < 0) goto fail;
    }

    /* blocks: placement, lattice counts */
    counts = calloc((size_t)c->nblocks, sizeof *counts);
    nkeep = calloc((size_t)c->nblocks, sizeof *nkeep);
    if (!counts || !nkeep) {
        log_error("%s: out of memory", c->path);
        goto fail;
    }
    /* the blocks' lattice sizes first: a dx far too fine is refused before any work */
    double all = 0;
    for (int bi = 0; bi < c->nblocks; bi++) {
        double npts = 1;
        for (int a = 0; a < d; a++) npts *= floor((c->blocks[bi].hi[a] - c->blocks[bi].lo[a]) / dx + 0.5);
        all += npts;
    }
    if (particles_fit(c, "the blocks", all)) goto fail;
    size_t total = 0;
    for (int bi = 0; bi < c->nblocks; bi++) {
        const case_block *k = &c->blocks[bi];
        if (check_block_in_tank(c, k, b) < 0) goto fail;
        double npts = 1;
        for (int a = 0; a < 3; a++) counts[bi][a] = 1;
        for (int a = 0; a < d; a++) {
            double q = (k->hi[a] - k->lo[a]) / dx;
            double r = floor(q + 0.5);
            if (fabs(q - r) > 1e-6)
                log_warn("%s:%d: [block:%s] box: %c extent %g m is %g dx, not a whole number; "
                         "using %.0f layers (%g m)",
                         c->path, k->line, k->name, pb_axis[a], k->hi[a] - k->lo[a], q, r, r * dx);
            if (r > (double)INT32_MAX) r = (double)INT32_MAX;
            counts[bi][a] = (long)r;
            npts *= r;
        }
        if (npts > (double)INT32_MAX) {
            log_error("%s:%d: [block:%s] box: %.3g particles at dx = %g m: more than %d", c->path,
                      k->line, k->name, npts, dx, INT32_MAX);
            goto fail;
        }
        size_t n = (size_t)npts, kept = 0;
        double p[3];
        for (size_t i = 0; i < n; i++) {
            lattice_point(k, counts[bi], d, dx, i, p);
            if (keep_point(c, bi, p)) kept++;
        }
        if (kept == 0) {
            log_error("%s:%d: [block:%s] box: the block has no particles (%s)", c->path, k->line,
                      k->name,
                      n == 0 ? "it is thinner than dx/2 on some axis"
                             : "it lies inside an earlier block");
            goto fail;
        }
        nkeep[bi] = kept;
        total += kept;
        if (total > (size_t)INT32_MAX) {
            log_error("%s: more than %d particles at dx = %g m", c->path, INT32_MAX, dx);
            goto fail;
        }
    }

    /* fill */
    if (part_alloc(ps, d, total) < 0) {
        log_error("%s: out of memory for %zu particles", c->path, total);
        goto fail;
    }
    ps->dx = dx;
    ps->h = c->h_over_dx * dx;
    double gv = fabs(c->gravity[vert]);
    double vol = d == 2 ? dx * dx : dx * dx * dx;
    size_t m = 0;
    for (int bi = 0; bi < c->nblocks; bi++) {
        const case_block *k = &c->blocks[bi];
        size_t n = (size_t)counts[bi][0] * (size_t)counts[bi][1] * (size_t)counts[bi][2];
        double p[3];
        for (size_t i = 0; i < n; i++) {
            lattice_point(k, counts[bi], d, dx, i, p);
            if (!keep_point(c, bi, p)) continue;
            double pr, rho;
            particles_hydrostatic(c, c0, k->level - p[vert], gv, &pr, &rho);
            for (int a = 0; a < d; a++) {
                ps->x[a][m] = p[a];
                ps->v[a][m] = k->velocity[a];
            }
            ps->p[m] = pr;
            ps->rho[m] = rho;
            ps->mass[m] = rho * vol;
            ps->id[m] = (int32_t)m;
            ps->kind[m] = PART_FLUID;
            m++;
        }
    }
    ps->n = m;
    free(counts);
    free(nkeep);
    return 0;
fail:
    free(counts);
    free(nkeep);
    part_free(ps);
    boundary_free(b);
    return -1;
}

/* ---------------------------------------------------------------- writing */

int particles_write(const case_t *c, const part_set *ps, const boundary_set *b, const char *ppath,
                    const char *bpath) {
    if (strcmp(ppath, bpath) == 0) {
        log_error("%s: particles and boundary would be the same file", ppath);
        return -1;
    }
    char inputs[2048];
    inputs[0] = 0;
    if (h5f_input_line(inputs, sizeof inputs, "case", c->path) < 0) return -1;
    h5f_meta meta;
    memset(&meta, 0, sizeof meta);
    meta.crs_wkt = NULL;
    meta.inputs = inputs;

    /* staging name for the boundary: boundary_write_file commits it there atomically, and it is
     * renamed over bpath only after the particles are committed */
    char stage[1100];
    if (snprintf(stage, sizeof stage, "%s.new.tmp", bpath) >= (int)sizeof stage) {
        log_error("%s: path too long", bpath);
        return -1;
    }
    h5f_writer pw;
    if (h5f_create(&pw, ppath, "particles", PART_SCHEMA_VERSION, &meta) < 0) return -1;
    if (part_write_group(pw.file, ps) < 0) {
        h5f_abort(&pw);
        return -1;
    }
    if (boundary_write_file(stage, b, &meta) < 0) {
        h5f_abort(&pw);
        unlink(stage);
        return -1;
    }
    if (h5f_commit(&pw) < 0) {
        unlink(stage);
        return -1;
    }
    if (rename(stage, bpath) < 0) {
        log_error("%s: cannot rename %s over it: %s (%s is already written)", bpath, stage,
                  strerror(errno), ppath);
        unlink(stage);
        return -1;
    }
    return 0;
}
