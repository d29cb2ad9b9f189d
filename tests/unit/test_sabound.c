/* Unit tests of the SA-SPH boundary integrals (common/sabound.c) against brute-force grid
 * integration of the kernel over the region outside the fluid. Tolerance 1 % of the term's
 * scale: what docs/notes/sa-sph.md asks of the quadrature. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "boundary.h"
#include "sabound.h"

typedef int (*outside_fn)(const double *x);

static int out_below(const double *x) { return x[1] < 0; }                /* bed y = 0 */
static int out_corner(const double *x) { return x[1] < 0 || x[0] < 0; }   /* tank corner */
static int out_below3(const double *x) { return x[2] < 0; }
static int out_corner3(const double *x) { return x[2] < 0 || x[0] < 0 || x[1] < 0; }
static int out_edge3(const double *x) { return x[2] < 0 || x[0] < 0; }    /* box edge */
static int out_slot3(const double *x) { return x[1] < 0 || x[1] > 0.012; } /* R = 0.02 */

/* brute force: gamma, gv, mg on a fine grid over the support of x0 */
static void brute(const kern *k, const double *x0, outside_fn out, double *gamma, double gv[3],
                  double mg[6]) {
    int n = k->dim == 2 ? 1200 : 160;
    double R = k->R, hstep = 2 * R / n, dv = pow(hstep, k->dim);
    *gamma = 0;
    memset(gv, 0, 3 * sizeof(double));
    memset(mg, 0, 6 * sizeof(double));
    int nz = k->dim == 3 ? n : 1;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            for (int l = 0; l < nz; l++) {
                double r[3] = {-R + (i + 0.5) * hstep, -R + (j + 0.5) * hstep,
                               k->dim == 3 ? -R + (l + 0.5) * hstep : 0};
                double s = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
                if (s >= R) continue;
                double x[3] = {x0[0] + r[0], x0[1] + r[1], x0[2] + r[2]};
                if (!out(x)) continue;
                *gamma += kern_w(k, s) * dv;
                double dwr = kern_dwr(k, s);
                for (int a = 0; a < 3; a++) gv[a] += dwr * r[a] * dv;
                if (s > 0) {
                    double e[3] = {r[0] / s, r[1] / s, r[2] / s}, ws = dwr * s * s * dv;
                    mg[0] += ws * e[0] * e[0];
                    mg[1] += ws * e[1] * e[1];
                    mg[2] += ws * e[2] * e[2];
                    mg[3] += ws * e[0] * e[1];
                    mg[4] += ws * e[0] * e[2];
                    mg[5] += ws * e[1] * e[2];
                }
            }
}

static double scale_of(const kern *k) { return kern_dw(k, k->h) * -1; } /* |W'(h)| */

static void check_close(const char *what, double got, double want, double scale) {
    if (fabs(got - want) > 0.01 * scale) {
        print_error("%s: got %.6g want %.6g (scale %.3g)\n", what, got, want, scale);
        fail();
    }
}

static void compare(const kern *k, const sab_terms *t, const double *x0, outside_fn out) {
    double g, gv[3], mg[6];
    brute(k, x0, out, &g, gv, mg);
    check_close("gamma", t->gamma, g, 0.5);
    double sgv = scale_of(k) * pow(k->h, k->dim - 1) * 2;
    for (int a = 0; a < k->dim; a++) check_close("gv", t->gv[a], gv[a], sgv);
    for (int a = 0; a < 6; a++) check_close("mg", t->mg[a], mg[a], sgv * k->h);
}

static void build_2d_walls(boundary_set *b, const double *pts, int npts) {
    boundary_init(b, 2);
    for (int i = 0; i < npts; i++) boundary_add_vertex(b, pts[2 * i], pts[2 * i + 1], 0);
    double vel[3] = {0, 0, 0};
    for (int i = 0; i + 1 < npts; i++) {
        int32_t idx[2] = {i, i + 1};
        boundary_add_face(b, idx, 2, 0, vel, 0);
    }
}

static void run_2d(int ktype, const double *pts, int npts, outside_fn out, const double *x0,
                   int expect_fast_equal) {
    kern k;
    kern_init(&k, ktype, 2, 0.013);
    sab_ctx c;
    assert_int_equal(sab_init(&c, &k, 0), 0);
    boundary_set b;
    build_2d_walls(&b, pts, npts);
    assert_int_equal(sab_set_faces(&c, &b), 0);
    static int32_t cand[512];
    for (int i = 0; i < (int)b.nf; i++) cand[i] = i;
    sab_terms t, tr;
    assert_true(sab_compute(&c, x0, cand, (int)b.nf, &t) != SAB_NONE);
    compare(&k, &t, x0, out);
    assert_int_equal(sab_compute_rays(&c, x0, cand, (int)b.nf, &tr), SAB_SWEEP);
    compare(&k, &tr, x0, out);
    if (expect_fast_equal) check_close("fast vs rays gamma", t.gamma, tr.gamma, 0.5);
    sab_free(&c);
    boundary_free(&b);
}

static void test_plane_2d(void **state) {
    (void)state;
    double pts[] = {-1, 0, 1, 0};
    for (int kt = 0; kt < 2; kt++)
        for (double d = 1e-4; d < 0.026; d += 0.0041) {
            double x0[3] = {0.01, d, 0};
            run_2d(kt, pts, 2, out_below, x0, 1);
        }
}

static void test_gamma_half_on_wall(void **state) {
    (void)state;
    for (int dim = 2; dim <= 3; dim++)
        for (int kt = 0; kt < 2; kt++) {
            kern k;
            kern_init(&k, kt, dim, 0.1);
            sab_ctx c;
            assert_int_equal(sab_init(&c, &k, 0), 0);
            assert_true(fabs(c.pg[0] - 0.5) < 1e-3);
            assert_true(fabs(c.pg[c.nplane]) < 1e-12);
            assert_true(c.pf[0] > 0); /* gv points into the fluid */
            sab_free(&c);
        }
}

static void test_tiled_bed_2d(void **state) {
    (void)state;
    /* the bed made of 5 collinear sides must give the single-plane result */
    double pts[] = {-1, 0, -0.01, 0, 0.003, 0, 0.011, 0, 0.02, 0, 1, 0};
    double x0[3] = {0.004, 0.009, 0};
    run_2d(0, pts, 6, out_below, x0, 1);
}

static void test_many_faces_2d(void **state) {
    (void)state;
    /* a bed of 400 collinear sides (more than the stack buffer of near faces) must still give
     * the single-plane result */
    static double pts[802];
    for (int i = 0; i <= 400; i++) {
        pts[2 * i] = -0.04 + 0.0002 * i;
        pts[2 * i + 1] = 0;
    }
    double x0[3] = {0.0001, 0.007, 0};
    run_2d(0, pts, 401, out_below, x0, 1);
}

static void test_corner_2d(void **state) {
    (void)state;
    double pts[] = {0, 1, 0, 0, 1, 0};
    for (int kt = 0; kt < 2; kt++) {
        double x0a[3] = {0.0065, 0.0065, 0}, x0b[3] = {0.003, 0.017, 0}, x0c[3] = {0.0005, 0.001, 0};
        run_2d(kt, pts, 3, out_corner, x0a, 0);
        run_2d(kt, pts, 3, out_corner, x0b, 0);
        run_2d(kt, pts, 3, out_corner, x0c, 0);
    }
}

static void test_open_wall_top_2d(void **state) {
    (void)state;
    /* a wall that ends inside the support: the region above its top end is fluid */
    double pts[] = {0, 0.005, 0, -1};
    double x0[3] = {0.006, 0.0, 0};
    kern k;
    kern_init(&k, 0, 2, 0.013);
    sab_ctx c;
    sab_init(&c, &k, 0);
    boundary_set b;
    build_2d_walls(&b, pts, 2);
    sab_set_faces(&c, &b);
    int32_t cand[1] = {0};
    sab_terms t;
    assert_true(sab_compute(&c, x0, cand, 1, &t) != SAB_NONE);
    /* behind x = 0 only below y = 0.005: less than the full half plane, more than nothing */
    double full = c.pg[(int)(0.006 / c.dplane)];
    assert_true(t.gamma < 0.9 * full);
    assert_true(t.gamma > 0.3 * full);
    sab_free(&c);
    boundary_free(&b);
}

static void build_3d(boundary_set *b, int corner) {
    boundary_init(b, 3);
    double vel[3] = {0, 0, 0};
    /* bed z = 0 as 2 x 2 quads split into triangles, plus (corner) walls x = 0 and y = 0 */
    double L = 1;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) boundary_add_vertex(b, (i - 1) * L * (corner ? 0 : 1) + (corner ? i * L : 0),
                                                    (j - 1) * L * (corner ? 0 : 1) + (corner ? j * L : 0), 0);
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2; j++) {
            int32_t a = i * 3 + j, bb = (i + 1) * 3 + j, cc = (i + 1) * 3 + j + 1, d = i * 3 + j + 1;
            int32_t t1[3] = {a, bb, cc}, t2[3] = {a, cc, d};
            boundary_add_face(b, t1, 3, 0, vel, 0);
            boundary_add_face(b, t2, 3, 0, vel, 0);
        }
    if (corner) {
        int v0 = boundary_add_vertex(b, 0, 0, 0), v1 = boundary_add_vertex(b, 0, 2, 0);
        int v2 = boundary_add_vertex(b, 0, 2, 2), v3 = boundary_add_vertex(b, 0, 0, 2);
        int32_t q1[4] = {v0, v1, v2, v3};
        boundary_add_face(b, q1, 4, 0, vel, 1);
        int w1 = boundary_add_vertex(b, 2, 0, 0), w2 = boundary_add_vertex(b, 2, 0, 2);
        int32_t q2[4] = {v0, w1, w2, v3};
        boundary_add_face(b, q2, 4, 0, vel, 2);
    }
}

static void run_3d(int corner, const double *x0) {
    kern k;
    kern_init(&k, 0, 3, 0.1);
    sab_ctx c;
    assert_int_equal(sab_init(&c, &k, 0), 0);
    boundary_set b;
    build_3d(&b, corner);
    assert_int_equal(sab_set_faces(&c, &b), 0);
    int32_t cand[16];
    for (int i = 0; i < (int)b.nf; i++) cand[i] = i;
    sab_terms t;
    assert_true(sab_compute(&c, x0, cand, (int)b.nf, &t) != SAB_NONE);
    compare(&k, &t, x0, corner ? out_corner3 : out_below3);
    sab_free(&c);
    boundary_free(&b);
}

static void test_tiled_bed_3d(void **state) {
    (void)state;
    double x0[3] = {0.013, -0.021, 0.07};
    run_3d(0, x0);
    double x1[3] = {0.0, 0.0, 0.03}; /* right above the shared vertex of 6 triangles */
    run_3d(0, x1);
}

static void test_corner_3d(void **state) {
    (void)state;
    double x0[3] = {0.05, 0.05, 0.05};
    run_3d(1, x0);
    double x1[3] = {0.12, 0.03, 0.08};
    run_3d(1, x1);
}

/* a terrain z = f(x, y) triangulated on a grid of `cell` over [-1, 1]^2, two triangles per cell */
static void build_terrain(boundary_set *b, double cell, double (*f)(double, double)) {
    boundary_init(b, 3);
    double vel[3] = {0, 0, 0};
    int n = (int)lround(2 / cell) + 1;
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) {
            double x = -1 + i * cell, y = -1 + j * cell;
            boundary_add_vertex(b, x, y, f(x, y));
        }
    for (int j = 0; j + 1 < n; j++)
        for (int i = 0; i + 1 < n; i++) {
            int32_t a = j * n + i, bb = a + 1, cc = a + n + 1, d = a + n;
            int32_t t1[3] = {a, bb, cc}, t2[3] = {a, cc, d};
            boundary_add_face(b, t1, 3, 0, vel, 0);
            boundary_add_face(b, t2, 3, 0, vel, 0);
        }
}

/* the demo valley's curvature relative to the kernel: kappa R = 0.02 */
static double valley(double x, double y) { return 0.05 * y * y + 0.02 * x; }
static double ridge(double x, double y) { (void)x; return 0.5 * fabs(y); }
static int out_ridge(const double *x) { return x[2] < 0.5 * fabs(x[1]); }

/* The tiled-surface fast path on a curved triangulated terrain: most particles take it, and its
 * terms stay within the bounds its tolerance promises of the sweep over the true faces
 * (gamma to 0.005, the wall gradient to 6 %). Over a 27 degree ridge it must not be taken, and
 * the sweep matches brute force there. */
static void test_curved_terrain_3d(void **state) {
    (void)state;
    kern k;
    kern_init(&k, KERN_CUBIC, 3, 0.1);
    sab_ctx c;
    assert_int_equal(sab_init(&c, &k, 0), 0);
    boundary_set b;
    build_terrain(&b, 0.15, valley);
    assert_int_equal(sab_set_faces(&c, &b), 0);
    int32_t *cand = malloc(b.nf * sizeof(int32_t));
    for (size_t f = 0; f < b.nf; f++) cand[f] = (int32_t)f;
    int plane = 0, total = 0;
    double gerr = 0, verr = 0;
    for (int i = 0; i < 7; i++)
        for (int l = 0; l < 4; l++) {
            double x = -0.3 + 0.1 * i + 0.013 * l, y = -0.25 + 0.09 * i;
            double x0[3] = {x, y, valley(x, y) + (0.3 + 0.4 * l) * k.h};
            sab_terms t, tr;
            int kind = sab_compute(&c, x0, cand, (int)b.nf, &t);
            assert_int_equal(sab_compute_rays(&c, x0, cand, (int)b.nf, &tr), SAB_SWEEP);
            total++;
            if (kind != SAB_PLANE) continue;
            plane++;
            double dg = 0, ng = 0;
            for (int a = 0; a < 3; a++) {
                dg += (t.gv[a] - tr.gv[a]) * (t.gv[a] - tr.gv[a]);
                ng += tr.gv[a] * tr.gv[a];
            }
            gerr = fmax(gerr, fabs(t.gamma - tr.gamma));
            verr = fmax(verr, sqrt(dg / ng));
        }
    print_message("curved terrain: %d of %d particles on the plane path; gamma within %.2g, "
                  "gradient within %.2g %%\n", plane, total, gerr, 100 * verr);
    assert_true(plane >= total / 2);
    assert_true(gerr <= 0.005);
    assert_true(verr <= 0.06);
    boundary_free(&b);
    sab_free(&c);

    assert_int_equal(sab_init(&c, &k, 0), 0);
    build_terrain(&b, 0.125, ridge); /* y = 0 on a vertex row: the faces are the exact V */
    assert_int_equal(sab_set_faces(&c, &b), 0);
    cand = realloc(cand, b.nf * sizeof(int32_t));
    for (size_t f = 0; f < b.nf; f++) cand[f] = (int32_t)f;
    double x1[3] = {0.02, 0.03, 0.5 * 0.03 + 0.8 * k.h};
    sab_terms t;
    assert_int_equal(sab_compute(&c, x1, cand, (int)b.nf, &t), SAB_SWEEP);
    compare(&k, &t, x1, out_ridge);
    free(cand);
    boundary_free(&b);
    sab_free(&c);
}

static void test_segment_crossing(void **state) {
    (void)state;
    kern k;
    kern_init(&k, 0, 2, 0.01);
    sab_ctx c;
    sab_init(&c, &k, 0);
    double pts[] = {-1, 0, 1, 0};
    boundary_set b;
    build_2d_walls(&b, pts, 2);
    sab_set_faces(&c, &b);
    double a[3] = {0, 0.001, 0}, bb[3] = {0, -0.001, 0}, frac;
    assert_int_equal(sab_segment_crosses(&c, 0, a, bb, &frac), 1);
    assert_true(fabs(frac - 0.5) < 1e-12);
    double e[3] = {0, 0.002, 0};
    assert_int_equal(sab_segment_crosses(&c, 0, a, e, &frac), 0);
    sab_free(&c);
    boundary_free(&b);
}

/* ---------------------------------------------------------------- edge tables */

/* Every term of a against b, each within tol of its scale: the plane terms at the wall (d = 0)
 * for the integrals, times the wall speed for the wall-velocity sums. */
static void check_terms(const sab_ctx *c, const sab_terms *a, const sab_terms *b, double uw,
                        double tol, double *worst) {
    double sg = 0.5, sv = fabs(c->pf[0]), sp = fabs(c->ppm[0]), sm = fabs(c->pma[0]);
    double sl = fabs(c->pl[0]);
    struct { const double *x, *y; int n; double scale; const char *name; } f[] = {
        {&a->gamma, &b->gamma, 1, sg, "gamma"}, {a->gv, b->gv, 3, sv, "gv"},
        {a->mg, b->mg, 6, sm, "mg"},            {a->pm, b->pm, 3, sp, "pm"},
        {a->q, b->q, 3, sv, "q"},               {&a->qw, &b->qw, 1, sv * uw, "qw"},
        {&a->lno, &b->lno, 1, sl, "lno"},       {a->lnow, b->lnow, 3, sl * uw, "lnow"},
        {a->lfn, b->lfn, 6, sl, "lfn"},         {a->lfnw, b->lfnw, 3, sl * uw, "lfnw"},
        {a->lan, b->lan, 6, sl, "lan"},         {a->lanw, b->lanw, 3, sl * uw, "lanw"},
    };
    for (size_t i = 0; i < sizeof f / sizeof f[0]; i++)
        for (int j = 0; j < f[i].n; j++) {
            double e = fabs(f[i].x[j] - f[i].y[j]) / f[i].scale;
            *worst = fmax(*worst, e);
            if (e > tol) {
                print_error("%s[%d]: %.6g against %.6g (%.2g of its scale)\n", f[i].name, j,
                            f[i].x[j], f[i].y[j], e);
                fail();
            }
        }
}

/* Scenes for the faces-apart path (h = 0.01, R = 0.02), 3D or 2D (the section y = 0.5, with
 * z as y): a box's inside at an edge (bed z = 0 and a wall x = 0 moving along y at uw, fluid
 * at x, z > 0), an obstacle x in [0, 0.5], z in [0, 0.1] standing on the bed (x < 0 or z > 0.1
 * fluid; its wall x = 0 and top, no bottom face), and a box's corner (bed, walls x = 0, y = 0). */
enum { SCENE_EDGE, SCENE_OBSTACLE, SCENE_CORNER };

static void scene_quad(boundary_set *b, const double q[4][3], int slip, const double *vel) {
    int32_t idx[4];
    for (int i = 0; i < 4; i++) idx[i] = boundary_add_vertex(b, q[i][0], q[i][1], q[i][2]);
    boundary_add_face(b, idx, 4, slip, vel, 0);
}

static void scene_segment(boundary_set *b, double x0, double y0, double x1, double y1, int slip,
                          const double *vel) {
    int32_t idx[2] = {boundary_add_vertex(b, x0, y0, 0), boundary_add_vertex(b, x1, y1, 0)};
    boundary_add_face(b, idx, 2, slip, vel, 0);
}

static void build_scene(boundary_set *b, int dim, int scene, double uw) {
    double v0[3] = {0, 0, 0}, vw[3] = {0, dim == 3 ? uw : 0, dim == 3 ? 0 : uw};
    boundary_init(b, dim);
    double lo = scene == SCENE_OBSTACLE ? -1 : 0;
    if (dim == 2) {
        scene_segment(b, lo, 0, 1, 0, 0, v0);
        if (scene == SCENE_EDGE) scene_segment(b, 0, 0, 0, 1, 1, vw);
        if (scene == SCENE_OBSTACLE) {
            scene_segment(b, 0, 0, 0, 0.1, 1, vw);
            scene_segment(b, 0, 0.1, 0.5, 0.1, 0, v0);
        }
        return;
    }
    const double bed[4][3] = {{lo, 0, 0}, {1, 0, 0}, {1, 1, 0}, {lo, 1, 0}};
    scene_quad(b, bed, 0, v0);
    if (scene == SCENE_OBSTACLE) {
        const double side[4][3] = {{0, 0, 0}, {0, 1, 0}, {0, 1, 0.1}, {0, 0, 0.1}};
        const double top[4][3] = {{0, 0, 0.1}, {0.5, 0, 0.1}, {0.5, 1, 0.1}, {0, 1, 0.1}};
        scene_quad(b, side, 1, vw);
        scene_quad(b, top, 0, v0);
        return;
    }
    const double wall[4][3] = {{0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}};
    scene_quad(b, wall, 1, vw);
    if (scene == SCENE_CORNER) {
        const double wall2[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}};
        scene_quad(b, wall2, 0, v0);
    }
}

static int out_obstacle(const double *x) { /* z as y in 2D */
    double z = x[2] != 0 ? x[2] : x[1];
    return z < 0 || (x[0] > 0 && x[0] < 0.5 && z < 0.1);
}
static int out_obstacle3(const double *x) { return x[2] < 0 || (x[0] > 0 && x[0] < 0.5 && x[2] < 0.1); }

/* Particle positions about a scene's feature, on a 10 x 10 grid in units of R (3D: the corner
 * diagonal for SCENE_CORNER). Returns 0 for a point inside the solid. */
static int scene_point(int dim, int scene, int i, int j, double R, double x0[3]) {
    double a = 0.01 + 0.11 * i, h = 0.01 + 0.11 * j;
    double x = a * R, z = h * R, y = 0.5;
    if (scene == SCENE_OBSTACLE) { /* about the wall's foot (i < 5) or the top edge (i >= 5) */
        x = i < 5 ? -(0.02 + 0.2 * i) * R : (-1 + 0.22 * (i - 5)) * R;
        z = i < 5 ? z : 0.1 + (-1 + 0.2 * j) * R;
        if (x > 0 && z < 0.1) return 0;
    }
    if (scene == SCENE_CORNER) y = (0.05 + 0.1 * ((i + j) % 10)) * R;
    x0[0] = x;
    x0[1] = dim == 3 ? y : z;
    x0[2] = dim == 3 ? z : 0;
    return 1;
}

/* Where the near faces are apart, each face's own integrals (plane tables, or the edge tables
 * of its disc cut by one line) replace the sweep: inside a box's edge, at an obstacle's foot
 * and outside its top edge. Against a sweep of 256 (3D) or 64 (2D) times the default rays,
 * every term within 0.3 % of its scale (measured: 0.11 %; the default sweep's own error there
 * reaches 4 % in 3D), and against brute force within 1 %. A box's corner stays on the sweep. */
static void test_face_tables(void **state) {
    (void)state;
    for (int dim = 2; dim <= 3; dim++)
        for (int kt = 0; kt < 2; kt++)
            for (int scene = SCENE_EDGE; scene <= SCENE_CORNER; scene++) {
                if (dim == 2 && scene == SCENE_CORNER) continue; /* 2D: the edge is a corner */
                kern k;
                kern_init(&k, kt, dim, 0.01);
                sab_ctx c, fine;
                assert_int_equal(sab_init(&c, &k, 0), 0);
                assert_int_equal(sab_init(&fine, &k, dim == 3 ? 256 : 96 * 64), 0);
                boundary_set b;
                double uw = 0.3, R = k.R, worst = 0;
                build_scene(&b, dim, scene, uw);
                assert_int_equal(sab_set_faces(&c, &b), 0);
                assert_int_equal(sab_set_faces(&fine, &b), 0);
                int32_t cand[4] = {0, 1, 2, 3};
                int nc = (int)b.nf, ntab = 0, total = 0;
                for (int i = 0; i < 10; i++)
                    for (int j = 0; j < 10; j++) {
                        double x0[3];
                        if (!scene_point(dim, scene, i, j, R, x0)) continue;
                        sab_terms t, ref;
                        int kind = sab_compute(&c, x0, cand, nc, &t);
                        if (sab_compute_rays(&fine, x0, cand, nc, &ref) == SAB_NONE) {
                            assert_int_equal(kind, SAB_NONE);
                            continue;
                        }
                        total++;
                        if (kind != SAB_PLANE) continue;
                        ntab++;
                        check_terms(&c, &t, &ref, uw, 0.003, &worst);
                    }
                print_message("%dD, kernel %d, scene %d: %d of %d particles on the tables, every "
                              "term within %.2g of its scale of a fine sweep\n",
                              dim, kt, scene, ntab, total, worst);
                if (scene == SCENE_CORNER) assert_true(ntab < total / 2);
                else assert_true(ntab > total * 3 / 4);
                double x1[3] = {(scene == SCENE_OBSTACLE ? -0.3 : 0.3) * R, 0.5, 0.4 * R};
                if (dim == 2) x1[1] = 0.4 * R, x1[2] = 0;
                sab_terms t;
                if (scene != SCENE_CORNER) {
                    assert_int_equal(sab_compute(&c, x1, cand, nc, &t), SAB_PLANE);
                    compare(&k, &t, x1, scene == SCENE_EDGE ? (dim == 3 ? out_edge3 : out_corner)
                                                            : (dim == 3 ? out_obstacle3 : out_obstacle));
                }
                sab_free(&c);
                sab_free(&fine);
                boundary_free(&b);
            }
}

/* A slot narrower than R (walls y = 0 and y = 0.6 R): the faces are apart, and the terms are
 * the two planes'. */
static void test_slot_tables(void **state) {
    (void)state;
    kern k;
    kern_init(&k, 0, 3, 0.01);
    sab_ctx c;
    assert_int_equal(sab_init(&c, &k, 0), 0);
    boundary_set b;
    double vel[3] = {0, 0, 0}, R = k.R;
    boundary_init(&b, 3);
    const double w0[4][3] = {{-1, 0, -1}, {1, 0, -1}, {1, 0, 1}, {-1, 0, 1}};
    const double w1[4][3] = {{-1, 0.6 * R, -1}, {1, 0.6 * R, -1}, {1, 0.6 * R, 1}, {-1, 0.6 * R, 1}};
    scene_quad(&b, w0, 0, vel);
    scene_quad(&b, w1, 0, vel);
    assert_int_equal(sab_set_faces(&c, &b), 0);
    int32_t cand[2] = {0, 1};
    double x0[3] = {0, 0.2 * R, 0};
    sab_terms t;
    assert_int_equal(sab_compute(&c, x0, cand, 2, &t), SAB_PLANE);
    double want = c.pg[(int)lround(0.2 * R / c.dplane)] + c.pg[(int)lround(0.4 * R / c.dplane)];
    assert_true(fabs(t.gamma - want) < 1e-3);
    compare(&k, &t, x0, out_slot3);
    boundary_free(&b);
    sab_free(&c);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_gamma_half_on_wall), cmocka_unit_test(test_plane_2d),
        cmocka_unit_test(test_tiled_bed_2d),       cmocka_unit_test(test_many_faces_2d),       cmocka_unit_test(test_corner_2d),
        cmocka_unit_test(test_open_wall_top_2d),   cmocka_unit_test(test_tiled_bed_3d),
        cmocka_unit_test(test_corner_3d),          cmocka_unit_test(test_segment_crossing),
        cmocka_unit_test(test_curved_terrain_3d),  cmocka_unit_test(test_face_tables),
        cmocka_unit_test(test_slot_tables),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
