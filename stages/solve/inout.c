/* inout: the open boundaries of a run, [inlet:NAME] and [outlet:NAME] (SPHERA's inlet sections
 * with a velocity law, and its outlet sections). An inlet adds layers of particles on a lattice
 * of its section at the rate of its hydrograph Q(t) (or of a constant velocity); an outlet
 * removes the particles that crossed its section. Both keep the volume balance (initial +
 * entered - left - in the domain = 0 to rounding), written to run/flow.csv every flow_interval
 * and to run/summary.txt. The set-up reserves room for every particle the inlets will add by
 * t_end, so the particle arrays never grow during the run; new particles take the ids after the
 * initial ones. The state a restart needs (layers emitted, counters, the flow rows) is part of
 * the checkpoint (/solver/inout, /solver/flow). Without an inlet or an outlet s->inout is NULL
 * and nothing here runs. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "log.h"
#include "textfile.h"
#include "wall.h"

enum { INOUT_MAXV = CASE_MAX_COORDS / 3 + 1 };

/* A section in the solver's frame: 2D a segment (v[0], v[1]), 3D a planar convex polygon. */
typedef struct {
    int nv;
    double v[INOUT_MAXV][3];
    double c[3];   /* the vertices' mean */
    double n0[3];  /* unit normal: 2D the left of v0 -> v1, 3D by the vertex order (Newell) */
    double n[3];   /* n0 or -n0: towards the side the water goes to (inlet: into the domain) */
    double size;   /* largest distance of a vertex from c (m) */
} inout_section;

typedef struct {
    const case_inlet *cs;
    inout_section sec;
    int nlat;
    double *lat;         /* nlat x 3: the wet lattice points on the section */
    double *p, *rho, *m; /* per point: hydrostatic pressure, density, mass */
    double vlayer;       /* sum of the layer's m/rho0 (m3; m2 in 2D) */
    double top;          /* the highest wet lattice point's height (m) */
    int32_t *face;       /* the frontier faces on the section, which move with the inflow */
    int nface;
    double uface;        /* the speed they were last given */
    int nq;              /* hydrograph rows (0: the velocity law) */
    double *qt, *qv, *qw; /* times, discharges, int_qt[0]^qt[k] Q dt */
    double q_velocity;   /* the velocity law's discharge u vlayer / dx */
    long layers, count;  /* state: layers and particles emitted */
    double volume;       /* state: their sum of m/rho0 */
} inout_inlet;

typedef struct {
    const case_outlet *cs;
    inout_section sec;
    int has_level;       /* a fixed-level outlet (a buffer up to R past the section) */
    double level;
    long count;          /* state: particles removed */
    double volume;       /* state: their sum of m/rho0 */
} inout_outlet;

struct inout_state {
    int nin, nout;
    inout_inlet *in;
    inout_outlet *out;
    double initial;      /* sum of m/rho0 of the initial particles */
    double next_id;      /* state: the id of the next particle an inlet adds */
    double next_row;     /* state: the time of the next row of run/flow.csv */
    int ncol, warned;
    size_t nrow, rowcap;
    double *rows;        /* state: nrow x ncol */
    /* fixed-level outlets, by particle id (NULL without): state */
    double *vbuf;        /* n_ids x 3: the velocity a particle entered a buffer with */
    uint8_t *inbuf;      /* n_ids: it is in a buffer (vbuf holds) */
};

/* ---------------------------------------------------------------- vectors */

static double inout_dot(const double a[3], const double b[3]) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void inout_cross(const double a[3], const double b[3], double out[3]) {
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

/* v / |v| into v; returns |v| */
static double inout_unit(double v[3]) {
    double l = sqrt(inout_dot(v, v));
    if (l > 0)
        for (int a = 0; a < 3; a++) v[a] /= l;
    return l;
}

/* ---------------------------------------------------------------- sections */

/* 3D: the Newell normal of the polygon, then planarity and convexity; 0 or -1 after log_error */
static int inout_polygon_normal(const solver *s, inout_section *q, const char *what, int line) {
    double nn[3] = {0, 0, 0};
    for (int k = 0; k < q->nv; k++) {
        const double *a = q->v[k], *b = q->v[(k + 1) % q->nv];
        nn[0] += (a[1] - b[1]) * (a[2] + b[2]);
        nn[1] += (a[2] - b[2]) * (a[0] + b[0]);
        nn[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    memcpy(q->n0, nn, sizeof nn);
    if (!(inout_unit(q->n0) > 1e-12 * q->size * q->size)) {
        log_error("%s:%d: [%s] section: the polygon has no area", s->case_path, line, what);
        return -1;
    }
    for (int k = 0; k < q->nv; k++) {
        const double *a = q->v[k], *b = q->v[(k + 1) % q->nv], *c = q->v[(k + 2) % q->nv];
        double d[3], e[3], x[3];
        for (int ax = 0; ax < 3; ax++) {
            d[ax] = b[ax] - a[ax];
            e[ax] = c[ax] - b[ax];
            x[ax] = a[ax] - q->c[ax];
        }
        inout_cross(d, e, nn);
        if (fabs(inout_dot(x, q->n0)) > 1e-9 * q->size || inout_dot(nn, q->n0) < 0) {
            log_error("%s:%d: [%s] section: vertex %d: the polygon is not planar and convex "
                      "(vertices in order around it)", s->case_path, line, what, k + 1);
            return -1;
        }
    }
    return 0;
}

/* The section of `coords` (the case's ncoords numbers), its normal oriented along dir (zero:
 * towards the domain box's middle, or away from it when away is set); 0 or -1 after log_error. */
static int inout_section_make(const solver *s, inout_section *q, const double *coords,
                              int ncoords, const double dir[3], int away, const char *what,
                              int line) {
    int d = s->par.dim;
    memset(q, 0, sizeof *q);
    q->nv = ncoords / d;
    for (int k = 0; k < q->nv; k++)
        for (int a = 0; a < d; a++) q->v[k][a] = coords[d * k + a];
    for (int k = 0; k < q->nv; k++)
        for (int a = 0; a < 3; a++) q->c[a] += q->v[k][a] / q->nv;
    for (int k = 0; k < q->nv; k++) {
        double r[3] = {q->v[k][0] - q->c[0], q->v[k][1] - q->c[1], q->v[k][2] - q->c[2]};
        q->size = fmax(q->size, sqrt(inout_dot(r, r)));
    }
    if (!(q->size > 0)) {
        log_error("%s:%d: [%s] section: its vertices coincide", s->case_path, line, what);
        return -1;
    }
    if (d == 2) {
        double t[3] = {q->v[1][0] - q->v[0][0], q->v[1][1] - q->v[0][1], 0};
        inout_unit(t);
        q->n0[0] = -t[1];
        q->n0[1] = t[0];
    } else if (inout_polygon_normal(s, q, what, line)) {
        return -1;
    }
    double side[3] = {dir[0], dir[1], dir[2]};
    if (inout_dot(side, side) == 0)
        for (int a = 0; a < d; a++)
            side[a] = (away ? -1 : 1) * (0.5 * (s->grid.lo[a] + s->grid.hi[a]) - q->c[a]);
    double sg = inout_dot(side, q->n0);
    if (sg == 0) {
        log_error("%s:%d: [%s] cannot tell the section's sides apart (the domain box's middle "
                  "lies on its plane); give direction = a vector", s->case_path, line, what);
        return -1;
    }
    for (int a = 0; a < 3; a++) q->n[a] = sg > 0 ? q->n0[a] : -q->n0[a];
    return 0;
}

/* Whether point x, projected on the section's plane, lies inside the section (within tol m). */
static int inout_section_inside(const inout_section *q, int dim, const double x[3], double tol) {
    if (dim == 2) {
        double t[3] = {q->v[1][0] - q->v[0][0], q->v[1][1] - q->v[0][1], 0};
        double L = inout_unit(t), r[3] = {x[0] - q->v[0][0], x[1] - q->v[0][1], 0};
        double u = inout_dot(r, t);
        return u >= -tol && u <= L + tol;
    }
    for (int k = 0; k < q->nv; k++) {
        const double *a = q->v[k], *b = q->v[(k + 1) % q->nv];
        double e[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        double r[3] = {x[0] - a[0], x[1] - a[1], x[2] - a[2]}, c[3];
        inout_cross(e, r, c);
        if (inout_dot(c, q->n0) < -tol * sqrt(inout_dot(e, e))) return 0;
    }
    return 1;
}

/* ---------------------------------------------------------------- the hydrograph */

/* One row "t, Q" (comma- or blank-separated) into v; 1 done, 0 not two numbers. */
static int inout_csv_row(const char *line, double v[2]) {
    const char *p = line;
    for (int k = 0; k < 2; k++) {
        while (*p == ' ' || *p == '\t' || (k && *p == ',')) p++;
        char *end;
        errno = 0;
        v[k] = strtod(p, &end);
        if (end == p || errno || !isfinite(v[k])) return 0;
        p = end;
    }
    while (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n') p++;
    return *p == 0;
}

/* Appends row (t, q) of line `ln` to the inlet's hydrograph: time increasing, q >= 0; 0 or -1
 * after log_error naming the file and line. */
static int inout_hydro_add(inout_inlet *in, const char *path, int ln, const double v[2],
                           int *last_ln) {
    if (v[1] < 0) {
        log_error("%s:%d: discharge %g is negative", path, ln, v[1]);
        return -1;
    }
    if (in->nq > 0 && !(v[0] > in->qt[in->nq - 1])) {
        log_error("%s:%d: time %g does not increase (%g on line %d before it)", path, ln, v[0],
                  in->qt[in->nq - 1], *last_ln);
        return -1;
    }
    double *t = realloc(in->qt, (size_t)(in->nq + 1) * sizeof *t);
    if (t) in->qt = t;
    double *q = t ? realloc(in->qv, (size_t)(in->nq + 1) * sizeof *q) : NULL;
    if (!q) {
        log_error("%s: out of memory", path);
        return -1;
    }
    in->qv = q;
    in->qt[in->nq] = v[0];
    in->qv[in->nq++] = v[1];
    *last_ln = ln;
    return 0;
}

/* The running integral qw[k] = int_qt[0]^qt[k] Q dt (trapezoids: Q is linear between rows). */
static int inout_hydro_integral(inout_inlet *in) {
    in->qw = malloc((size_t)in->nq * sizeof *in->qw);
    if (!in->qw) return -1;
    in->qw[0] = 0;
    for (int k = 1; k < in->nq; k++)
        in->qw[k] = in->qw[k - 1] + 0.5 * (in->qv[k - 1] + in->qv[k]) * (in->qt[k] - in->qt[k - 1]);
    return 0;
}

/* Reads the inlet's hydrograph CSV: comment lines (#), blank lines, one optional header line
 * before the first row; 0 or -1 after log_error naming the file and line. */
static int inout_hydro_read(inout_inlet *in) {
    const char *path = in->cs->discharge;
    FILE *f = fopen(path, "r");
    if (!f) {
        log_error("%s: cannot read the hydrograph of [inlet:%s]: %s", path, in->cs->name,
                  strerror(errno));
        return -1;
    }
    char buf[1024];
    int ln = 0, last_ln = 0, header = 0, rc = 0;
    while (!rc && fgets(buf, sizeof buf, f)) {
        ln++;
        const char *p = buf + strspn(buf, " \t");
        if (*p == '#' || *p == '\n' || *p == '\r' || *p == 0) continue;
        double v[2];
        if (!inout_csv_row(p, v)) {
            if (in->nq == 0 && !header++) continue; /* the header */
            buf[strcspn(buf, "\r\n")] = 0;
            log_error("%s:%d: expected a row 't, Q' (two numbers), got '%s'", path, ln, buf);
            rc = -1;
        } else {
            rc = inout_hydro_add(in, path, ln, v, &last_ln);
        }
    }
    fclose(f);
    if (!rc && in->nq == 0) {
        log_error("%s: the hydrograph of [inlet:%s] has no rows 't, Q'", path, in->cs->name);
        rc = -1;
    }
    if (!rc && inout_hydro_integral(in)) {
        log_error("%s: out of memory", path);
        rc = -1;
    }
    return rc;
}

/* The row k with qt[k] <= t < qt[k + 1] (0 before the first row, nq - 1 after the last). */
static int inout_hydro_row(const inout_inlet *in, double t) {
    int lo = 0, hi = in->nq - 1;
    if (t >= in->qt[hi]) return hi;
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (in->qt[mid] <= t) lo = mid;
        else hi = mid;
    }
    return lo;
}

/* The inlet's discharge at time t: the hydrograph (linear between rows, constant beyond them),
 * or the velocity law's. */
static double inout_discharge(const inout_inlet *in, double t) {
    if (in->nq == 0) return in->q_velocity;
    int k = inout_hydro_row(in, t);
    if (t <= in->qt[0] || k == in->nq - 1) return in->qv[k];
    double w = (t - in->qt[k]) / (in->qt[k + 1] - in->qt[k]);
    return in->qv[k] + w * (in->qv[k + 1] - in->qv[k]);
}

/* int_qt[0]^t Q dt, negative before the first row */
static double inout_hydro_w(const inout_inlet *in, double t) {
    int k = inout_hydro_row(in, t);
    if (t <= in->qt[0]) return in->qv[0] * (t - in->qt[0]);
    return in->qw[k] + 0.5 * (in->qv[k] + inout_discharge(in, t)) * (t - in->qt[k]);
}

/* The volume the inlet has let in by time t: int_0^t Q dt. */
static double inout_volume_at(const inout_inlet *in, double t) {
    if (in->nq == 0) return in->q_velocity * t;
    return inout_hydro_w(in, t) - inout_hydro_w(in, 0);
}

/* ---------------------------------------------------------------- the inlet's lattice */

/* The in-plane frame of a section: e1, e2 (3D: e2 up the steepest line, or x and y on a level
 * section; 2D: e1 along the segment). */
static void inout_frame(const solver *s, const inout_section *q, double e1[3], double e2[3]) {
    memset(e1, 0, 3 * sizeof *e1);
    memset(e2, 0, 3 * sizeof *e2);
    if (s->par.dim == 2) {
        for (int a = 0; a < 2; a++) e1[a] = q->v[1][a] - q->v[0][a];
        inout_unit(e1);
        return;
    }
    double up[3] = {0, 0, 1}, ex[3] = {1, 0, 0};
    double k = inout_dot(up, q->n0);
    for (int a = 0; a < 3; a++) e2[a] = up[a] - k * q->n0[a];
    if (inout_unit(e2) < 1e-6) {
        k = inout_dot(ex, q->n0);
        for (int a = 0; a < 3; a++) e1[a] = ex[a] - k * q->n0[a];
        inout_unit(e1);
        inout_cross(q->n0, e1, e2);
    } else {
        inout_cross(e2, q->n0, e1);
    }
}

/* Appends point x to the inlet's lattice (room for cap points); 0 or -1 when out of memory. */
static int inout_lattice_add(inout_inlet *in, const double x[3], size_t *cap) {
    if ((size_t)in->nlat == *cap) {
        *cap = *cap * 2 + 64;
        double *l = realloc(in->lat, *cap * 3 * sizeof *l);
        if (!l) return -1;
        in->lat = l;
    }
    memcpy(in->lat + 3 * in->nlat++, x, 3 * sizeof *x);
    return 0;
}

/* The section's wet lattice points: spacing dx in the frame (inout_frame), centred on the
 * section's extent along each frame axis, inside the section and at or below the level. */
static int inout_lattice(const solver *s, inout_inlet *in, double level) {
    const inout_section *q = &in->sec;
    double e[2][3], lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY}, dx = s->par.dx;
    inout_frame(s, q, e[0], e[1]);
    int naxes = s->par.dim - 1, n[2] = {1, 1};
    for (int k = 0; k < q->nv; k++)
        for (int j = 0; j < naxes; j++) {
            double r[3] = {q->v[k][0] - q->c[0], q->v[k][1] - q->c[1], q->v[k][2] - q->c[2]};
            lo[j] = fmin(lo[j], inout_dot(r, e[j]));
            hi[j] = fmax(hi[j], inout_dot(r, e[j]));
        }
    for (int j = 0; j < naxes; j++) {
        n[j] = (int)floor((hi[j] - lo[j]) / dx + 1e-9);
        lo[j] += 0.5 * (hi[j] - lo[j] - n[j] * dx);
    }
    size_t cap = 0;
    for (int j = 0; j < n[1]; j++)
        for (int i = 0; i < n[0]; i++) {
            double x[3], u = lo[0] + (i + 0.5) * dx, w = naxes > 1 ? lo[1] + (j + 0.5) * dx : 0;
            for (int a = 0; a < 3; a++) x[a] = q->c[a] + u * e[0][a] + w * e[1][a];
            if (!inout_section_inside(q, s->par.dim, x, 1e-9 * q->size) ||
                x[s->par.vert] > level + 1e-9 * dx)
                continue;
            if (inout_lattice_add(in, x, &cap)) return -1;
        }
    return 0;
}

/* The hydrostatic state of each lattice point under the level (as spate-particles fills a
 * block: p = rho0 |g| (level - height) >= 0, rho from the EOS, m = rho dx^dim) and the layer's
 * volume. */
static int inout_lattice_state(const solver *s, inout_inlet *in, double level) {
    size_t n = (size_t)in->nlat;
    in->p = malloc(n * sizeof(double));
    in->rho = malloc(n * sizeof(double));
    in->m = malloc(n * sizeof(double));
    if (!in->p || !in->rho || !in->m) return -1;
    double g = sqrt(inout_dot(s->par.g, s->par.g)), vol = pow(s->par.dx, s->par.dim);
    in->vlayer = 0;
    for (size_t k = 0; k < n; k++) {
        double p = s->par.rho0 * g * (level - in->lat[3 * k + s->par.vert]);
        in->p[k] = p > 0 ? p : 0;
        in->rho[k] = sol_eos_rho(s, in->p[k]);
        in->p[k] = sol_eos_p(s, in->rho[k]);
        in->m[k] = in->rho[k] * vol;
        in->vlayer += in->m[k] / s->par.rho0;
    }
    return 0;
}

/* Every point of the first layer (the lattice dx/2 and 3 dx/2 past the section) inside the
 * domain box; 0 or -1 after log_error naming the case file and the inlet's line. */
static int inout_lattice_in_box(const solver *s, const inout_inlet *in) {
    const cells_grid *g = &s->grid;
    for (int k = 0; k < in->nlat; k++)
        for (double off = 0.5; off < 2; off += 1)
            for (int a = 0; a < s->par.dim; a++) {
                double x = in->lat[3 * k + a] + off * s->par.dx * in->sec.n[a];
                if (x >= g->lo[a] && x <= g->hi[a]) continue;
                const double *p = in->lat + 3 * k;
                log_error("%s:%d: [inlet:%s] section: its lattice point (%g, %g, %g) lies outside "
                          "the domain box [%g, %g] x [%g, %g] x [%g, %g]", s->case_path,
                          in->cs->line, in->cs->name, p[0], p[1], p[2], g->lo[0], g->hi[0],
                          g->lo[1], g->hi[1], g->lo[2], g->hi[2]);
                return -1;
            }
    return 0;
}

/* ---------------------------------------------------------------- the section's faces */

/* Whether frontier face f lies in the section's plane (within 1e-6 dx) and overlaps it: its
 * extent along the section's in-plane axes overlaps the section's. */
static int inout_face_on(const solver *s, const inout_section *q, size_t f) {
    const boundary_set *b = &s->bnd;
    double e[2][3], flo[2] = {INFINITY, INFINITY}, fhi[2] = {-INFINITY, -INFINITY};
    double qlo[2] = {INFINITY, INFINITY}, qhi[2] = {-INFINITY, -INFINITY}, tol = 1e-6 * s->par.dx;
    inout_frame(s, q, e[0], e[1]);
    int naxes = s->par.dim - 1;
    for (int j = 0; j < 4 && b->face[4 * f + j] >= 0; j++) {
        const double *v = b->vert + 3 * b->face[4 * f + j];
        double r[3] = {v[0] - q->c[0], v[1] - q->c[1], s->par.dim == 3 ? v[2] - q->c[2] : 0};
        if (fabs(inout_dot(r, q->n0)) > tol) return 0;
        for (int k = 0; k < naxes; k++) {
            flo[k] = fmin(flo[k], inout_dot(r, e[k]));
            fhi[k] = fmax(fhi[k], inout_dot(r, e[k]));
        }
    }
    for (int k = 0; k < q->nv; k++)
        for (int j = 0; j < naxes; j++) {
            double r[3] = {q->v[k][0] - q->c[0], q->v[k][1] - q->c[1], q->v[k][2] - q->c[2]};
            qlo[j] = fmin(qlo[j], inout_dot(r, e[j]));
            qhi[j] = fmax(qhi[j], inout_dot(r, e[j]));
        }
    for (int j = 0; j < naxes; j++)
        if (!(fhi[j] > qlo[j] + tol && flo[j] < qhi[j] - tol)) return 0;
    return 1;
}

/* The frontier faces on the inlet's section; 0 or -1 when out of memory. */
static int inout_faces_find(const solver *s, inout_inlet *in) {
    in->face = malloc((s->bnd.nf + 1) * sizeof *in->face);
    if (!in->face) return -1;
    for (size_t f = 0; f < s->bnd.nf; f++)
        if (inout_face_on(s, &in->sec, f)) in->face[in->nface++] = (int32_t)f;
    return 0;
}

/* The inlet's faces move at its speed now along its normal, as a piston would (SPHERA's inlet
 * faces): the boundary terms of the water leaving them then see no expansion (with faces at
 * rest, the bottom rows of the 2D flume were pulled onto the bed, 1e5 reflections in 5 s, and the
 * water crowded to 1.5 times the particles its depth holds). Before the boundary method is set up
 * (ready = 0) the boundary set's velocities are written, which the method copies; later through
 * the method's face_velocity, only when the speed changed. */
static void inout_faces_move(solver *s, inout_inlet *in, int ready) {
    double u = inout_discharge(in, s->t) * s->par.dx / in->vlayer;
    if (ready && u == in->uface) return;
    in->uface = u;
    for (int k = 0; k < in->nface; k++) {
        double v[3] = {u * in->sec.n[0], u * in->sec.n[1], u * in->sec.n[2]};
        if (ready) wall_of(s)->face_velocity(s, (size_t)in->face[k], v);
        else memcpy(s->bnd.vel + 3 * (size_t)in->face[k], v, sizeof v);
    }
}

/* ---------------------------------------------------------------- set-up */

/* A warning when the inlet's fastest speed is above c0 / 10 (a Mach number above 0.1). */
static void inout_speed_check(const solver *s, const inout_inlet *in) {
    double q = in->q_velocity;
    for (int k = 0; k < in->nq; k++) q = fmax(q, in->qv[k]);
    double u = q * s->par.dx / in->vlayer;
    if (10 * u > s->par.c0)
        log_warn("%s:%d: [inlet:%s]: the water enters at up to %.4g m/s, above c0 / 10 = %.4g m/s; "
                 "set [fluid] c0 >= %.4g m/s", s->case_path, in->cs->line, in->cs->name, u,
                 s->par.c0 / 10, 10 * u);
}

/* One inlet: section, lattice, hydrostatic state, law; 0 or -1 after log_error. */
static int inout_inlet_setup(solver *s, inout_inlet *in, const case_inlet *c) {
    char what[CASE_NAME_MAX + 8];
    snprintf(what, sizeof what, "inlet:%s", c->name);
    in->cs = c;
    if (inout_section_make(s, &in->sec, c->coords, c->ncoords, c->direction, 0, what, c->line))
        return -1;
    double top = -INFINITY;
    for (int k = 0; k < in->sec.nv; k++) top = fmax(top, in->sec.v[k][s->par.vert]);
    double level = c->has_level ? c->level : top;
    if (inout_lattice(s, in, level) || (in->nlat > 0 && inout_lattice_state(s, in, level))) {
        log_error("out of memory for the lattice of [%s]", what);
        return -1;
    }
    if (in->nlat == 0) {
        log_error("%s:%d: [%s] has no wet lattice point: its section is narrower than dx = %g m "
                  "or lies above its level", s->case_path, c->line, what, s->par.dx);
        return -1;
    }
    if (inout_lattice_in_box(s, in)) return -1;
    in->top = -INFINITY;
    for (int k = 0; k < in->nlat; k++) in->top = fmax(in->top, in->lat[3 * k + s->par.vert]);
    if (c->law == CASE_INLET_DISCHARGE && inout_hydro_read(in)) return -1;
    in->q_velocity = c->velocity * in->vlayer / s->par.dx;
    inout_speed_check(s, in);
    if (inout_faces_find(s, in)) {
        log_error("out of memory for the faces of [%s]", what);
        return -1;
    }
    inout_faces_move(s, in, 0);
    return 0;
}

/* The particles the inlets add by t_end (and two layers each to spare). */
static size_t inout_capacity(const solver *s, const struct inout_state *st) {
    size_t n = 0;
    double t = s->par.t_end * (1 + 1e-6);
    for (int i = 0; i < st->nin; i++) {
        const inout_inlet *in = &st->in[i];
        n += (size_t)in->nlat * (size_t)(floor(inout_volume_at(in, t) / in->vlayer) + 2);
    }
    return n;
}

/* The fixed-level outlets' state by id (none: nothing); 0 or -1 after log_error. */
static int inout_buffers_alloc(solver *s) {
    struct inout_state *st = s->inout;
    int any = 0;
    for (int k = 0; k < st->nout; k++) any |= st->out[k].has_level;
    if (!any) return 0;
    st->vbuf = calloc(3 * s->n_ids + 1, sizeof *st->vbuf);
    st->inbuf = calloc(s->n_ids + 1, 1);
    if (st->vbuf && st->inbuf) return 0;
    log_error("out of memory for the fixed-level outlets of %zu particles", s->n_ids);
    return -1;
}

/* the columns of run/flow.csv: t, per inlet Q and the volume in, per outlet the volume out, the
 * domain box's outflow, the volume in the domain, the balance */
static int inout_ncol(const struct inout_state *st) { return 1 + 2 * st->nin + st->nout + 3; }

static void inout_row_add(solver *s);

int inout_setup(solver *s) {
    const case_t *c = &s->cs;
    if (c->ninlets == 0 && c->noutlets == 0) return 0;
    struct inout_state *st = calloc(1, sizeof *st);
    if (!st) return -1;
    s->inout = st;
    st->in = calloc((size_t)c->ninlets + 1, sizeof *st->in);
    st->out = calloc((size_t)c->noutlets + 1, sizeof *st->out);
    if (!st->in || !st->out) return -1;
    for (; st->nin < c->ninlets; st->nin++)
        if (inout_inlet_setup(s, &st->in[st->nin], &c->inlets[st->nin])) return -1;
    for (; st->nout < c->noutlets; st->nout++) {
        const case_outlet *o = &c->outlets[st->nout];
        char what[CASE_NAME_MAX + 8];
        snprintf(what, sizeof what, "outlet:%s", o->name);
        st->out[st->nout].cs = o;
        st->out[st->nout].has_level = o->has_level;
        st->out[st->nout].level = o->level;
        if (inout_section_make(s, &st->out[st->nout].sec, o->coords, o->ncoords, o->direction, 1,
                               what, o->line))
            return -1;
    }
    for (size_t i = 0; i < s->ps.n; i++) st->initial += s->ps.mass[i] / s->par.rho0;
    st->next_id = (double)s->n_ids;
    size_t extra = inout_capacity(s, st);
    if (s->n_ids + extra >= INT32_MAX || part_reserve(&s->ps, s->n_ids + extra)) {
        log_error("%s: the inlets need room for %zu more particles: too many", s->case_path,
                  extra);
        return -1;
    }
    s->n_ids += extra;
    if (inout_buffers_alloc(s)) return -1;
    st->ncol = inout_ncol(st);
    st->next_row = c->flow_interval;
    inout_row_add(s);
    int nface = 0;
    for (int i = 0; i < st->nin; i++) nface += st->in[i].nface;
    log_info("%d inlets (room for %zu particles, %d moving faces), %d outlets", st->nin, extra,
             nface, st->nout);
    return 0;
}

/* Frees what one inlet's set-up allocated (any of it NULL). */
static void inout_inlet_release(inout_inlet *in) {
    free(in->lat);
    free(in->p);
    free(in->rho);
    free(in->m);
    free(in->qt);
    free(in->qv);
    free(in->qw);
    free(in->face);
}

void inout_free(solver *s) {
    struct inout_state *st = s->inout;
    if (!st) return;
    for (int i = 0; st->in && i < s->cs.ninlets; i++) /* an inlet's set-up may have failed */
        inout_inlet_release(&st->in[i]);
    free(st->in);
    free(st->out);
    free(st->rows);
    free(st->vbuf);
    free(st->inbuf);
    free(st);
    s->inout = NULL;
}

/* ---------------------------------------------------------------- a step */

enum { INOUT_AWAY = 0, INOUT_GONE = 1, INOUT_BUFFER = 2 };

/* Where particle i is for outlet o: past the section and to be removed (a free outlet: on its
 * outside, less than 2 R past the plane, inside the section; a fixed-level one: the same up to
 * 3 R, but beyond R or above the level), in a fixed-level outlet's buffer (up to R past it, at
 * or below the level), or away from it. */
static int inout_outlet_where(const solver *s, const inout_outlet *o, size_t i) {
    double x[3] = {s->ps.x[0][i], s->ps.x[1][i], s->par.dim == 3 ? s->ps.x[2][i] : 0};
    const inout_section *q = &o->sec;
    double r[3] = {x[0] - q->c[0], x[1] - q->c[1], x[2] - q->c[2]}, R = s->par.R;
    double d = inout_dot(r, q->n);
    if (!(d > 0 && d < (o->has_level ? 3 : 2) * R) || !inout_section_inside(q, s->par.dim, x, 0))
        return INOUT_AWAY;
    if (o->has_level && d <= R && x[s->par.vert] <= o->level) return INOUT_BUFFER;
    return INOUT_GONE;
}

/* The outlet particle i has crossed (inout_outlet_where), or -1 (check_remove's rule). */
static int inout_crossed(const solver *s, size_t i, const void *arg) {
    const struct inout_state *st = arg;
    for (int k = 0; k < st->nout; k++)
        if (inout_outlet_where(s, &st->out[k], i) == INOUT_GONE) return k;
    return -1;
}

/* A particle in a fixed-level outlet's buffer keeps the velocity it entered with (less any
 * backward part along the normal) and takes the hydrostatic pressure of the level, so that the
 * water in the domain sees a reservoir at that level past the section. */
static void inout_buffer_set(solver *s, const inout_outlet *o, size_t i) {
    struct inout_state *st = s->inout;
    part_set *ps = &s->ps;
    size_t id = (size_t)ps->id[i];
    double *vb = st->vbuf + 3 * id;
    if (!st->inbuf[id]) {
        double vn = 0;
        for (int a = 0; a < s->par.dim; a++) vn += ps->v[a][i] * o->sec.n[a];
        for (int a = 0; a < s->par.dim; a++) vb[a] = ps->v[a][i] - (vn < 0 ? vn : 0) * o->sec.n[a];
        st->inbuf[id] = 1;
    }
    for (int a = 0; a < s->par.dim; a++) ps->v[a][i] = vb[a];
    double g = sqrt(inout_dot(s->par.g, s->par.g));
    double p = s->par.rho0 * g * (o->level - ps->x[s->par.vert][i]);
    ps->rho[i] = sol_eos_rho(s, p > 0 ? p : 0);
    ps->p[i] = sol_eos_p(s, ps->rho[i]);
    s->scan_valid = 0; /* the last update's scan no longer holds */
}

/* The fixed-level outlets' buffers (after the removal). */
static void inout_buffers(solver *s) {
    struct inout_state *st = s->inout;
    if (!st->vbuf) return;
    for (size_t i = 0; i < s->ps.n; i++)
        for (int k = 0; k < st->nout; k++)
            if (st->out[k].has_level && inout_outlet_where(s, &st->out[k], i) == INOUT_BUFFER) {
                inout_buffer_set(s, &st->out[k], i);
                break;
            }
}

/* Removes the particles past the outlets, counting them per outlet. */
static void inout_outlets(solver *s) {
    struct inout_state *st = s->inout;
    if (st->nout == 0) return;
    long cnt[CASE_MAX_OUTLETS] = {0};
    double vol[CASE_MAX_OUTLETS] = {0};
    size_t n = s->ps.n;
    check_remove(s, inout_crossed, st, cnt, vol);
    for (int k = 0; k < st->nout; k++) {
        st->out[k].count += cnt[k];
        st->out[k].volume += vol[k];
    }
    if (s->ps.n != n) s->grid.act_n = SIZE_MAX; /* the next sort is the global one */
    inout_buffers(s);
}

/* Adds one layer of inlet `in`, dist past its place dx/2 behind the section, moving at the
 * inlet's speed now; 0, or -1 when the room reserved at set-up is used up. */
static int inout_layer(solver *s, inout_inlet *in, double dist) {
    struct inout_state *st = s->inout;
    part_set *ps = &s->ps;
    if (ps->n + (size_t)in->nlat > s->n_ids) return -1;
    double u = inout_discharge(in, s->t) * s->par.dx / in->vlayer;
    double off = 0.5 * s->par.dx + dist;
    for (int k = 0; k < in->nlat; k++) {
        size_t i = ps->n++;
        for (int a = 0; a < s->par.dim; a++) {
            ps->x[a][i] = in->lat[3 * k + a] + off * in->sec.n[a];
            ps->v[a][i] = u * in->sec.n[a];
        }
        ps->rho[i] = in->rho[k];
        ps->p[i] = in->p[k];
        ps->mass[i] = in->m[k];
        ps->id[i] = (int32_t)st->next_id;
        st->next_id += 1;
        ps->kind[i] = PART_FLUID;
        in->volume += in->m[k] / s->par.rho0;
    }
    in->count += in->nlat;
    in->layers++;
    return 0;
}

/* The piston: while the inflow is on (Q > 0), the particles within 3 dx/2 past the section
 * (inside it, at or below the top of its wet lattice) move at the inlet's velocity now, a plug
 * flow through the section, so that the water there, the last layer and any initial water, makes
 * room for the next layer at the rate it comes in. With Q = 0 they move freely (water near the
 * wall behind the section may then fall). The step's scan is void once one is set.
 * (Setting the normal velocity only, the rest kept, was tried: on the 2D flume of
 * tests/physics/inlet_outlet_2d.sh the outlet was still 2.1 % above the inlet over t = 3-5 s,
 * 1.0 % with the plug, and 5 % against 0.7 % in the 3D channel.) */
static void inout_piston(solver *s, const inout_inlet *in) {
    part_set *ps = &s->ps;
    double u = inout_discharge(in, s->t) * s->par.dx / in->vlayer, lim = 1.5 * s->par.dx;
    if (!(u > 0)) return;
    for (size_t i = 0; i < ps->n; i++) {
        double x[3] = {ps->x[0][i], ps->x[1][i], s->par.dim == 3 ? ps->x[2][i] : 0};
        double r[3] = {x[0] - in->sec.c[0], x[1] - in->sec.c[1], x[2] - in->sec.c[2]};
        double d = inout_dot(r, in->sec.n);
        if (d < 0 || d >= lim || x[s->par.vert] > in->top + 0.5 * s->par.dx ||
            !inout_section_inside(&in->sec, s->par.dim, x, 0.5 * s->par.dx))
            continue;
        for (int a = 0; a < s->par.dim; a++) ps->v[a][i] = u * in->sec.n[a];
        /* the last update's scan (|v|max, the flags) no longer holds: a fresh one, as after a
         * restart from this state */
        s->scan_valid = 0;
    }
}

/* The layers inlet `in` owes by now: one for every vlayer of int_0^t Q dt, each placed the
 * distance it would have moved since its volume was complete. */
static void inout_inlet_step(solver *s, inout_inlet *in) {
    inout_piston(s, in);
    double V = inout_volume_at(in, s->t);
    while ((double)(in->layers + 1) * in->vlayer <= V) {
        double dist = (V - (double)(in->layers + 1) * in->vlayer) / in->vlayer * s->par.dx;
        if (inout_layer(s, in, dist)) {
            if (!s->inout->warned++)
                log_warn("[inlet:%s]: the room reserved for its particles is used up at t = %g s",
                         in->cs->name, s->t);
            return;
        }
        s->grid.act_n = SIZE_MAX; /* the next sort is the global one */
        s->scan_valid = 0;        /* the last update's scan did not see them */
    }
}

/* the volume in the domain now: sum of m/rho0 */
static double inout_domain_volume(const solver *s) {
    double v = 0;
    for (size_t i = 0; i < s->ps.n; i++) v += s->ps.mass[i] / s->par.rho0;
    return v;
}

/* The balance's terms now: entered, left (outlets and the domain box's outflow), in the domain. */
static void inout_totals(const solver *s, double *in, double *left, double *dom) {
    const struct inout_state *st = s->inout;
    *in = 0;
    *left = s->stats.outflow_volume;
    for (int i = 0; i < st->nin; i++) *in += st->in[i].volume;
    for (int k = 0; k < st->nout; k++) *left += st->out[k].volume;
    *dom = inout_domain_volume(s);
}

/* A row of run/flow.csv for the state now (inout_ncol's columns). */
static void inout_row_add(solver *s) {
    struct inout_state *st = s->inout;
    if (st->nrow == st->rowcap) {
        size_t cap = st->rowcap * 2 + 64;
        double *r = realloc(st->rows, cap * (size_t)st->ncol * sizeof *r);
        if (!r) return; /* the row is left out; run/flow.csv says so by its gap */
        st->rows = r;
        st->rowcap = cap;
    }
    double *r = st->rows + st->nrow++ * (size_t)st->ncol, tin, tleft, dom;
    int c = 0;
    r[c++] = s->t;
    for (int i = 0; i < st->nin; i++) {
        r[c++] = inout_discharge(&st->in[i], s->t);
        r[c++] = st->in[i].volume;
    }
    for (int k = 0; k < st->nout; k++) r[c++] = st->out[k].volume;
    inout_totals(s, &tin, &tleft, &dom);
    r[c++] = s->stats.outflow_volume;
    r[c++] = dom;
    r[c++] = st->initial + tin - tleft - dom;
}

void inout_step(solver *s) {
    struct inout_state *st = s->inout;
    if (!st) return;
    inout_outlets(s);
    for (int i = 0; i < st->nin; i++) {
        inout_inlet_step(s, &st->in[i]);
        inout_faces_move(s, &st->in[i], 1);
    }
    double eps = 1e-9 * s->par.t_end;
    if (s->t >= st->next_row - eps) {
        while (st->next_row <= s->t + eps) st->next_row += s->cs.flow_interval;
        inout_row_add(s);
    }
}

/* ---------------------------------------------------------------- outputs and restart */

int inout_write(solver *s) {
    const struct inout_state *st = s->inout;
    if (!st) return 0;
    char path[1100], tmp[1110];
    snprintf(path, sizeof path, "%s/flow.csv", s->run_dir);
    FILE *f = txt_open(path, tmp, sizeof tmp);
    if (!f) return -1;
    fprintf(f, "# spate-solve inlets and outlets: q_NAME the inlet's discharge (m3/s), in_NAME the "
               "volume entered, out_NAME the volume left through the outlet, outflow the volume "
               "left through the domain box, domain the volume in it, balance = initial + in - "
               "out - outflow - domain (m3; m2/s and m2 in 2D)\nt");
    for (int i = 0; i < st->nin; i++)
        fprintf(f, ",q_%s,in_%s", st->in[i].cs->name, st->in[i].cs->name);
    for (int k = 0; k < st->nout; k++) fprintf(f, ",out_%s", st->out[k].cs->name);
    fprintf(f, ",outflow,domain,balance\n");
    for (size_t r = 0; r < st->nrow; r++)
        for (int c = 0; c < st->ncol; c++)
            fprintf(f, "%.12g%c", st->rows[r * (size_t)st->ncol + c], c + 1 < st->ncol ? ',' : '\n');
    return txt_commit(f, tmp, path);
}

/* the state a restart needs, as numbers: next id, next row time, per inlet layers, count,
 * volume, per outlet count, volume */
static size_t inout_state_len(const struct inout_state *st) {
    return 2 + 3 * (size_t)st->nin + 2 * (size_t)st->nout;
}

int inout_checkpoint(const solver *s, hid_t file) {
    const struct inout_state *st = s->inout;
    if (!st) return 0;
    size_t n = inout_state_len(st), k = 0;
    double *v = malloc(n * sizeof *v);
    if (!v) return -1;
    v[k++] = st->next_id;
    v[k++] = st->next_row;
    for (int i = 0; i < st->nin; i++) {
        v[k++] = (double)st->in[i].layers;
        v[k++] = (double)st->in[i].count;
        v[k++] = st->in[i].volume;
    }
    for (int o = 0; o < st->nout; o++) {
        v[k++] = (double)st->out[o].count;
        v[k++] = st->out[o].volume;
    }
    int rc = h5f_write_f64(file, "solver/inout", v, n) ||
             h5f_write_f64_2d(file, "solver/flow", st->rows, st->nrow, (size_t)st->ncol);
    if (!rc && st->vbuf)
        rc = h5f_write_f64(file, "solver/outlet_v", st->vbuf, 3 * s->n_ids) ||
             h5f_write_u8(file, "solver/outlet_in", st->inbuf, s->n_ids);
    free(v);
    return rc;
}

/* Takes the state v (inout_state_len numbers) and the flow rows (nrow x ncol) over. */
static void inout_state_set(struct inout_state *st, const double *v, double *rows, size_t nrow) {
    size_t k = 0;
    st->next_id = v[k++];
    st->next_row = v[k++];
    for (int i = 0; i < st->nin; i++) {
        st->in[i].layers = (long)v[k++];
        st->in[i].count = (long)v[k++];
        st->in[i].volume = v[k++];
    }
    for (int o = 0; o < st->nout; o++) {
        st->out[o].count = (long)v[k++];
        st->out[o].volume = v[k++];
    }
    free(st->rows);
    st->rows = rows;
    st->nrow = st->rowcap = nrow;
}

/* The fixed-level outlets' state by id from the checkpoint f; 0 or -1 (wrong size, unreadable). */
static int inout_buffers_read(solver *s, hid_t f) {
    struct inout_state *st = s->inout;
    double *v = NULL;
    uint8_t *in = NULL;
    size_t nv = 0, nin = 0;
    int rc = h5f_read_f64(f, "solver/outlet_v", &v, &nv) ||
             h5f_read_u8(f, "solver/outlet_in", &in, &nin) || nv != 3 * s->n_ids ||
             nin != s->n_ids;
    if (!rc) {
        memcpy(st->vbuf, v, nv * sizeof *v);
        memcpy(st->inbuf, in, nin);
    }
    free(v);
    free(in);
    return rc ? -1 : 0;
}

int inout_restart(solver *s) {
    struct inout_state *st = s->inout;
    if (!st) return 0;
    char path[1100];
    snprintf(path, sizeof path, "%s/checkpoint.h5", s->run_dir);
    hid_t f = h5f_open(path, "checkpoint", SOL_CHECKPOINT_VERSION);
    if (f < 0) return -1;
    double *v = NULL, *rows = NULL;
    size_t n = 0, nrow = 0, ncol = 0;
    int rc = h5f_exists(f, "solver/inout") <= 0 || h5f_read_f64(f, "solver/inout", &v, &n) ||
             h5f_read_f64_2d(f, "solver/flow", &rows, &nrow, &ncol) ||
             (st->vbuf && inout_buffers_read(s, f));
    h5f_close(f);
    if (rc || n != inout_state_len(st) || ncol != (size_t)st->ncol) {
        log_error("%s: /solver/inout: the checkpoint does not hold the state of this case's %d "
                  "inlets and %d outlets", path, st->nin, st->nout);
        free(v);
        free(rows);
        return -1;
    }
    inout_state_set(st, v, rows, nrow);
    free(v);
    for (int i = 0; i < st->nin; i++) { /* their speed at the checkpoint's time */
        st->in[i].uface = NAN;
        inout_faces_move(s, &st->in[i], 1);
    }
    return 0;
}

void inout_summary(const solver *s, FILE *f) {
    const struct inout_state *st = s->inout;
    if (!st) return;
    double tin, tleft, dom;
    inout_totals(s, &tin, &tleft, &dom);
    double bal = st->initial + tin - tleft - dom;
    long nin = 0, nout = s->stats.outflow_count;
    for (int i = 0; i < st->nin; i++) nin += st->in[i].count;
    for (int k = 0; k < st->nout; k++) nout += st->out[k].count;
    if (!f) {
        log_info("volume: %.9g initial + %.9g entered (%ld particles) - %.9g left (%ld) - %.9g in "
                 "the domain = %.3g", st->initial, tin, nin, tleft, nout, dom, bal);
        return;
    }
    fprintf(f, "inlet_particles = %ld\nleft_particles = %ld\nvolume_initial_m3 = %.15g\n"
               "volume_entered_m3 = %.15g\nvolume_left_m3 = %.15g\nvolume_domain_m3 = %.15g\n"
               "volume_balance_m3 = %.6g\n",
            nin, nout, st->initial, tin, tleft, dom, bal);
}
