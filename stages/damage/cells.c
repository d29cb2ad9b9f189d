/* cells: the grid cells a polygon covers and the fraction of each inside it (see damage.h).
 *
 * For each cell row, DMG_SUBSAMPLE horizontal lines at the heights (k + 1/2)/N of the row are
 * cut by every ring of every polygon part (even-odd crossings, so holes drop out); the inside
 * intervals of the parts are united and their length is spread over the cells they cross. The
 * fraction of a cell is the mean over the lines of its inside length / cell width.
 *
 * Kept rather than GEOS's exact areas (OGR_G_Intersection of the polygon with each cell, or with
 * blocks of cells halved down to single cells): each clip through OGR is an overlay of its own,
 * which makes a building of a few cells one to two orders of magnitude slower, and this sampling
 * is exact along x and stays within area_tol along y (docs/speed.md, issue 27). */
#include <math.h>
#include <ogr_api.h>
#include <stdlib.h>
#include <string.h>

#include "../../common/log.h"
#include "damage.h"

typedef struct {
    double *x;          /* crossings of one part, or interval bounds a0 b0 a1 b1 ... */
    size_t n, cap;
} dmg_buf;

static int dmg_buf_push(dmg_buf *b, double v) {
    if (b->n == b->cap) {
        size_t nc = b->cap ? 2 * b->cap : 64;
        double *nx = realloc(b->x, nc * sizeof *nx);
        if (!nx) return -1;
        b->x = nx;
        b->cap = nc;
    }
    b->x[b->n++] = v;
    return 0;
}

static int dmg_cmp_f64(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* intervals are stored as pairs: sort by start */
static int dmg_cmp_pair(const void *a, const void *b) { return dmg_cmp_f64(a, b); }

static int dmg_nparts(OGRGeometryH g) {
    return wkbFlatten(OGR_G_GetGeometryType(g)) == wkbPolygon ? 1 : OGR_G_GetGeometryCount(g);
}
static OGRGeometryH dmg_part(OGRGeometryH g, int k) {
    return wkbFlatten(OGR_G_GetGeometryType(g)) == wkbPolygon ? g : OGR_G_GetGeometryRef(g, k);
}

/* Appends the inside intervals of one polygon part on the line y to iv (pairs a, b), using xs as
 * scratch for the crossings (half-open in y, so a vertex on the line counts once; a ring that is
 * not closed is closed here). 0 or -1 (out of memory). */
static int dmg_part_intervals(OGRGeometryH part, double y, dmg_buf *xs, dmg_buf *iv) {
    xs->n = 0;
    for (int r = 0; r < OGR_G_GetGeometryCount(part); r++) {
        OGRGeometryH ring = OGR_G_GetGeometryRef(part, r);
        int np = OGR_G_GetPointCount(ring);
        for (int k = 0; k < np; k++) {
            int k1 = (k + 1) % np;
            double ya = OGR_G_GetY(ring, k), yb = OGR_G_GetY(ring, k1);
            if ((ya <= y) == (yb <= y)) continue;
            double xa = OGR_G_GetX(ring, k), xb = OGR_G_GetX(ring, k1);
            if (dmg_buf_push(xs, xa + (y - ya) / (yb - ya) * (xb - xa)) < 0) return -1;
        }
    }
    if (xs->n > 1) qsort(xs->x, xs->n, sizeof *xs->x, dmg_cmp_f64); /* x may be NULL when empty */
    for (size_t j = 0; j + 1 < xs->n; j += 2)
        if (dmg_buf_push(iv, xs->x[j]) < 0 || dmg_buf_push(iv, xs->x[j + 1]) < 0) return -1;
    return 0;
}

/* Adds the inside length / cell width of the united intervals iv on one line to the row
 * acc[c - c0] of the window columns [c0, c1]. */
static void dmg_spread(dmg_buf *iv, const double gt[6], size_t c0, size_t c1, double *acc) {
    size_t m = iv->n / 2;
    if (m > 1) qsort(iv->x, m, 2 * sizeof *iv->x, dmg_cmp_pair); /* x may be NULL when empty */
    double dx = gt[1], xlo = gt[0] + (double)c0 * dx, xhi = gt[0] + (double)(c1 + 1) * dx;
    size_t j = 0;
    while (j < m) {
        double a = iv->x[2 * j], b = iv->x[2 * j + 1];
        for (j++; j < m && iv->x[2 * j] <= b; j++) /* unite overlapping parts */
            if (iv->x[2 * j + 1] > b) b = iv->x[2 * j + 1];
        a = fmax(a, xlo);
        b = fmin(b, xhi);
        if (!(b > a)) continue;
        size_t ca = (size_t)floor((a - gt[0]) / dx), cb = (size_t)floor((b - gt[0]) / dx);
        if (ca < c0) ca = c0;
        if (cb > c1) cb = c1;
        for (size_t c = ca; c <= cb; c++) {
            double lo = fmax(a, gt[0] + (double)c * dx), hi = fmin(b, gt[0] + (double)(c + 1) * dx);
            if (hi > lo) acc[c - c0] += (hi - lo) / dx;
        }
    }
}

/* The window of cells [r0, r1] x [c0, c1] under the envelope; 0 when it misses the grid. */
static int dmg_window(const OGREnvelope *e, size_t nx, size_t ny, const double gt[6],
                      size_t w[4]) {
    double dx = gt[1], dy = -gt[5];
    double c0 = floor((e->MinX - gt[0]) / dx), c1 = floor((e->MaxX - gt[0]) / dx);
    double r0 = floor((gt[3] - e->MaxY) / dy), r1 = floor((gt[3] - e->MinY) / dy);
    if (c1 < 0 || r1 < 0 || c0 > (double)nx - 1 || r0 > (double)ny - 1) return 0;
    w[0] = r0 < 0 ? 0 : (size_t)r0;
    w[1] = r1 > (double)ny - 1 ? ny - 1 : (size_t)r1;
    w[2] = c0 < 0 ? 0 : (size_t)c0;
    w[3] = c1 > (double)nx - 1 ? nx - 1 : (size_t)c1;
    return 1;
}

/* A polygon thinner than the sample spacing: the cell under a point on its surface. */
static int dmg_thin_polygon(OGRGeometryH geo, size_t nx, size_t ny, const double gt[6],
                            dmg_cells *out) {
    double area = OGR_G_Area(geo), cell = gt[1] * -gt[5];
    OGRGeometryH p = OGR_G_PointOnSurface(geo);
    if (!p) return 0;
    double X = OGR_G_GetX(p, 0), Y = OGR_G_GetY(p, 0);
    OGR_G_DestroyGeometry(p);
    double c = floor((X - gt[0]) / gt[1]), r = floor((gt[3] - Y) / -gt[5]);
    if (!(area > 0) || c < 0 || r < 0 || c >= (double)nx || r >= (double)ny) return 0;
    out->cell = malloc(sizeof *out->cell);
    out->w = malloc(sizeof *out->w);
    if (!out->cell || !out->w) return -1;
    out->cell[0] = (size_t)r * nx + (size_t)c;
    out->w[0] = fmin(1, area / cell);
    out->n = 1;
    out->grid_area = out->w[0] * cell;
    return 0;
}

/* Collects the cells of the window with a fraction > 0 into out. 0 or -1. */
static int dmg_collect(const double *acc, const size_t w[4], size_t nx, double cell,
                       dmg_cells *out) {
    size_t wc = w[3] - w[2] + 1, nw = (w[1] - w[0] + 1) * wc, n = 0;
    for (size_t k = 0; k < nw; k++) n += acc[k] > 1e-12;
    if (!n) return 0;
    out->cell = malloc(n * sizeof *out->cell);
    out->w = malloc(n * sizeof *out->w);
    if (!out->cell || !out->w) return -1;
    for (size_t k = 0; k < nw; k++) {
        if (!(acc[k] > 1e-12)) continue;
        double f = acc[k] / DMG_SUBSAMPLE;
        out->cell[out->n] = (w[0] + k / wc) * nx + w[2] + k % wc;
        out->w[out->n++] = f > 1 ? 1 : f;
        out->grid_area += (f > 1 ? 1 : f) * cell;
    }
    return 0;
}

/* Sum of |dx| over the edges of every ring: a polygon edge moves the midpoint-rule area of a
 * cell row by at most its east-west extent x half the sample spacing. */
static double dmg_ew_extent(OGRGeometryH geo) {
    double s = 0;
    for (int p = 0; p < dmg_nparts(geo); p++) {
        OGRGeometryH part = dmg_part(geo, p);
        for (int r = 0; r < OGR_G_GetGeometryCount(part); r++) {
            OGRGeometryH ring = OGR_G_GetGeometryRef(part, r);
            int np = OGR_G_GetPointCount(ring);
            for (int k = 0; k < np; k++)
                s += fabs(OGR_G_GetX(ring, (k + 1) % np) - OGR_G_GetX(ring, k));
        }
    }
    return s;
}

int dmg_cell_weights(const vec_layer *L, size_t i, size_t nx, size_t ny, const double gt[6],
                     dmg_cells *out) {
    memset(out, 0, sizeof *out);
    char label[128];
    if (L->f[i].type != VEC_POLYGON) {
        vec_label(L, i, label, sizeof label);
        log_error("%s: feature %s is not a polygon", L->path, label);
        return -1;
    }
    OGRGeometryH geo = OGR_F_GetGeometryRef((OGRFeatureH)L->f[i].feat);
    OGREnvelope e;
    OGR_G_GetEnvelope(geo, &e);
    size_t w[4];
    if (!dmg_window(&e, nx, ny, gt, w)) return 0;
    size_t wc = w[3] - w[2] + 1;
    double *acc = calloc((w[1] - w[0] + 1) * wc, sizeof *acc);
    dmg_buf xs = {0}, iv = {0};
    int rc = acc ? 0 : -1;
    for (size_t r = w[0]; rc == 0 && r <= w[1]; r++)
        for (int s = 0; rc == 0 && s < DMG_SUBSAMPLE; s++) {
            double y = gt[3] + ((double)r + (s + 0.5) / DMG_SUBSAMPLE) * gt[5];
            iv.n = 0;
            for (int p = 0; rc == 0 && p < dmg_nparts(geo); p++)
                rc = dmg_part_intervals(dmg_part(geo, p), y, &xs, &iv);
            if (rc == 0) dmg_spread(&iv, gt, w[2], w[3], acc + (r - w[0]) * wc);
        }
    if (rc == 0) rc = dmg_collect(acc, w, nx, gt[1] * -gt[5], out);
    if (rc == 0 && out->n == 0) rc = dmg_thin_polygon(geo, nx, ny, gt, out);
    out->area_tol = dmg_ew_extent(geo) * -gt[5] / (2.0 * DMG_SUBSAMPLE);
    free(acc);
    free(xs.x);
    free(iv.x);
    if (rc < 0) {
        dmg_cells_free(out);
        vec_label(L, i, label, sizeof label);
        log_error("%s: feature %s: out of memory for its cells", L->path, label);
    }
    return rc;
}

void dmg_cells_free(dmg_cells *c) {
    free(c->cell);
    free(c->w);
    memset(c, 0, sizeof *c);
}

/* dmg_mean() of the doubles f64, or of the floats f32 when f64 is NULL. */
static double dmg_mean_of(const dmg_cells *c, const double *f64, const float *f32, double *wsum) {
    double s = 0, ws = 0;
    for (size_t k = 0; k < c->n; k++) {
        double v = f64 ? f64[c->cell[k]] : f32[c->cell[k]];
        if (isnan(v)) continue;
        s += c->w[k] * v;
        ws += c->w[k];
    }
    if (wsum) *wsum = ws;
    return ws > 0 ? s / ws : NAN;
}

double dmg_mean(const dmg_cells *c, const double *field, double *wsum) {
    return dmg_mean_of(c, field, NULL, wsum);
}

double dmg_mean_f32(const dmg_cells *c, const float *field, double *wsum) {
    return dmg_mean_of(c, NULL, field, wsum);
}

double dmg_max(const dmg_cells *c, const double *field) {
    double m = NAN;
    for (size_t k = 0; k < c->n; k++) {
        double v = field[c->cell[k]];
        if (!isnan(v) && !(v <= m)) m = v;
    }
    return m;
}
