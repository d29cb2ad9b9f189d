/* Manning's bed roughness (bed.h): the node grid of the columns, the deposit of the particles'
 * volumes and momenta, the friction read back at each particle. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bed.h"
#include "log.h"
#include "scene.h"

struct bed_state {
    int nax;                /* horizontal axes: 1 in 2D, 2 in 3D */
    int ax[2];              /* their indices */
    int periodic[2];
    double lo[2], b[2];     /* first node, node spacing per axis */
    long nn[2];             /* nodes per axis */
    size_t nnode;
    double *inv_area;       /* per node 1 / its column's bed area (m^-2; m^-1 in 2D) */
    double *gn2;            /* per node g n^2 (m^(1/3)), the law's constant */
    double *vol, *mom[2];   /* this step's deposit: volume, volume x horizontal velocity */
    long limited;
};

/* One node axis over [lo, hi] of the domain: nodes b ~ 2 dx apart from lo; a periodic axis has
 * a whole number of spacings in its period, so the columns wrap. */
static void bed_axis(struct bed_state *d, int k, const cells_grid *g, int a, double dx) {
    double L = g->hi[a] - g->lo[a];
    d->ax[k] = a;
    d->lo[k] = g->lo[a];
    d->periodic[k] = g->periodic[a];
    if (d->periodic[k]) {
        d->nn[k] = lround(L / (2 * dx));
        if (d->nn[k] < 1) d->nn[k] = 1;
        d->b[k] = L / d->nn[k];
    } else {
        d->b[k] = 2 * dx;
        d->nn[k] = (long)floor(L / d->b[k]) + 2; /* the last node at or past hi */
    }
}

/* The length of [lo, hi] under the tent of half-width b centred on node X: b inside, less at an
 * edge (the node's column is cut by the domain's side). */
static double bed_tent_length(double X, double b, double lo, double hi) {
    double s = 0;
    double l = fmax(lo, X - b), r = fmin(hi, X);
    if (r > l) s += (r - l) - ((X - l) * (X - l) - (X - r) * (X - r)) / (2 * b);
    l = fmax(lo, X);
    r = fmin(hi, X + b);
    if (r > l) s += (r - l) - ((r - X) * (r - X) - (l - X) * (l - X)) / (2 * b);
    return s;
}

/* The Manning n at local point (x, y) from the map, or `uniform` where it has no value. */
static double bed_n_at(const ter_grid *t, const double origin[3], double x, double y,
                       double uniform) {
    size_t r, c;
    if (!t || !t->manning || ter_cell_of(t, x + origin[0], y + origin[1], &r, &c)) return uniform;
    double n = t->manning[r * t->nx + c];
    return isfinite(n) ? n : uniform;
}

/* Every node's inverse column area and g n^2; returns the nodes with a roughness. */
static size_t bed_fill_nodes(struct bed_state *d, const solver *s, const ter_grid *map,
                             double uniform) {
    double g = sqrt(s->par.g[0] * s->par.g[0] + s->par.g[1] * s->par.g[1] +
                    s->par.g[2] * s->par.g[2]);
    size_t rough = 0;
    for (long j = 0; j < (d->nax > 1 ? d->nn[1] : 1); j++)
        for (long i = 0; i < d->nn[0]; i++) {
            size_t q = (size_t)j * d->nn[0] + i;
            double X[2] = {d->lo[0] + i * d->b[0], d->nax > 1 ? d->lo[1] + j * d->b[1] : 0};
            double area = 1;
            for (int k = 0; k < d->nax; k++) {
                int a = d->ax[k];
                area *= d->periodic[k]
                            ? d->b[k]
                            : bed_tent_length(X[k], d->b[k], s->grid.lo[a], s->grid.hi[a]);
            }
            d->inv_area[q] = area > 0 ? 1 / area : 0;
            double n = d->nax > 1 ? bed_n_at(map, s->origin, X[0], X[1], uniform) : uniform;
            d->gn2[q] = g * n * n;
            if (n > 0) rough++;
        }
    return rough;
}

static void bed_release(struct bed_state *d) {
    if (!d) return;
    free(d->inv_area);
    free(d->gn2);
    free(d->vol);
    free(d->mom[0]);
    free(d->mom[1]);
    free(d);
}

static struct bed_state *bed_alloc(const solver *s) {
    struct bed_state *d = calloc(1, sizeof *d);
    if (!d) return NULL;
    d->nax = s->par.dim - 1;
    for (int a = 0, k = 0; a < s->par.dim; a++)
        if (a != s->par.vert) bed_axis(d, k++, &s->grid, a, s->par.dx);
    d->nnode = (size_t)d->nn[0] * (size_t)(d->nax > 1 ? d->nn[1] : 1);
    d->inv_area = malloc(d->nnode * sizeof(double));
    d->gn2 = malloc(d->nnode * sizeof(double));
    d->vol = malloc(d->nnode * sizeof(double));
    for (int k = 0; k < d->nax; k++) d->mom[k] = malloc(d->nnode * sizeof(double));
    if (!d->inv_area || !d->gn2 || !d->vol || !d->mom[0] || (d->nax > 1 && !d->mom[1])) {
        bed_release(d);
        return NULL;
    }
    return d;
}

int bed_setup(solver *s) {
    const case_t *c = &s->cs;
    const ter_grid *map = s->terrain && s->terrain->manning ? s->terrain : NULL;
    if (!(c->manning > 0) && !map) return 0;
    struct bed_state *d = bed_alloc(s);
    if (!d) {
        log_error("out of memory for the bed-roughness columns");
        return -1;
    }
    size_t rough = bed_fill_nodes(d, s, map, c->manning);
    if (!rough) { /* a map of zeros and no uniform n: a smooth bed */
        bed_release(d);
        return 0;
    }
    s->bed = d;
    log_info("bed roughness: Manning n %g%s, columns %.4g m apart (%zu of %zu with a roughness)",
             c->manning, map ? " and the scene's map" : "", d->b[0], rough, d->nnode);
    return 0;
}

/* The two nodes around coordinate x on node axis k and the weight of the second (linear). */
static inline void bed_nodes_of(const struct bed_state *d, int k, double x, long *i0, long *i1,
                                double *f) {
    long nn = d->nn[k];
    double u = (x - d->lo[k]) / d->b[k];
    if (d->periodic[k]) {
        u -= nn * floor(u / nn);
        long i = (long)u;
        if (i >= nn) i = nn - 1;
        *i0 = i;
        *i1 = i + 1 < nn ? i + 1 : 0;
        *f = u - i;
        return;
    }
    if (!(u > 0)) u = 0; /* NaN too: check_state reports it */
    if (u > nn - 1) u = nn - 1;
    long i = (long)u;
    if (i > nn - 2) i = nn - 2;
    *i0 = i;
    *i1 = i + 1;
    *f = u - i;
}

/* The (up to) four nodes of particle i and their weights; returns how many. */
static inline int bed_stencil(const struct bed_state *d, const part_set *ps, size_t i,
                              size_t q[4], double w[4]) {
    long a0, a1, b0 = 0, b1 = 0;
    double fa, fb = 0;
    bed_nodes_of(d, 0, ps->x[d->ax[0]][i], &a0, &a1, &fa);
    if (d->nax == 1) {
        q[0] = (size_t)a0, w[0] = 1 - fa;
        q[1] = (size_t)a1, w[1] = fa;
        return 2;
    }
    bed_nodes_of(d, 1, ps->x[d->ax[1]][i], &b0, &b1, &fb);
    size_t n0 = (size_t)d->nn[0];
    q[0] = b0 * n0 + a0, w[0] = (1 - fa) * (1 - fb);
    q[1] = b0 * n0 + a1, w[1] = fa * (1 - fb);
    q[2] = b1 * n0 + a0, w[2] = (1 - fa) * fb;
    q[3] = b1 * n0 + a1, w[3] = fa * fb;
    return 4;
}

/* The columns' volumes and horizontal momenta (as volume x velocity) of this state. Serial, in
 * particle order: the sums do not depend on the thread count. */
static void bed_deposit(struct bed_state *d, const part_set *ps) {
    memset(d->vol, 0, d->nnode * sizeof(double));
    for (int k = 0; k < d->nax; k++) memset(d->mom[k], 0, d->nnode * sizeof(double));
    for (size_t i = 0; i < ps->n; i++) {
        size_t q[4];
        double w[4], V = ps->mass[i] / ps->rho[i];
        int m = bed_stencil(d, ps, i, q, w);
        for (int j = 0; j < m; j++) {
            double wv = w[j] * V;
            d->vol[q[j]] += wv;
            for (int k = 0; k < d->nax; k++) d->mom[k][q[j]] += wv * ps->v[d->ax[k]][i];
        }
    }
}

void bed_add(solver *s) {
    struct bed_state *d = s->bed;
    if (!d) return;
    const part_set *ps = &s->ps;
    bed_deposit(d, ps);
    /* at most half the column velocity per step: k dt <= 1/2 (the first step has no dt yet,
     * and starts from the initial velocities) */
    double kmax = s->dt_prev > 0 ? 0.5 / s->dt_prev : INFINITY;
    long limited = 0;
#pragma omp parallel for schedule(static) reduction(+ : limited)
    for (size_t i = 0; i < ps->n; i++) {
        size_t q[4];
        double w[4], vol = 0, depth = 0, gn2 = 0, mom[2] = {0, 0};
        int m = bed_stencil(d, ps, i, q, w);
        for (int j = 0; j < m; j++) {
            vol += w[j] * d->vol[q[j]];
            depth += w[j] * d->vol[q[j]] * d->inv_area[q[j]];
            gn2 += w[j] * d->gn2[q[j]];
            for (int k = 0; k < d->nax; k++) mom[k] += w[j] * d->mom[k][q[j]];
        }
        if (!(vol > 0) || !(depth > 0) || !(gn2 > 0)) continue;
        double U[2] = {mom[0] / vol, mom[1] / vol}, u2 = 0;
        for (int k = 0; k < d->nax; k++) u2 += U[k] * U[k];
        double kf = gn2 * sqrt(u2) / (depth * cbrt(depth)); /* g n^2 |U| / d^(4/3) */
        if (kf > kmax) {
            kf = kmax;
            limited++;
        }
        for (int k = 0; k < d->nax; k++) s->a[d->ax[k]][i] -= kf * U[k];
    }
    d->limited += limited;
}

long bed_limited(const solver *s) { return s->bed ? s->bed->limited : 0; }

void bed_free(solver *s) {
    bed_release(s->bed);
    s->bed = NULL;
}
