/* Unit tests of SA-SPH's last guard against water through a frontier (wall_sa_move in
 * stages/solve/wall_sa_inline.h): a move that crosses a face from its fluid side is mirrored
 * back, again after a mirror that put the particle behind another face (a concave valley),
 * and a move from behind a face back to its fluid side is let through. The faces are a 2D V,
 * the fluid inside it (y > 3 |x|). */
#include "../../stages/solve/wall.h"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <string.h>

#include "log.h"

static solver s; /* big */
static sab_terms terms;
static const sab_terms *bt_of[1];
static uint32_t fstart[2];
static int32_t fidx[2];
static double px[3], py[3], pz[3], vx[3], vy[3], vz[3];

/* s with the V's two faces, one particle, one cell holding both faces */
static void v_setup(void) {
    memset(&s, 0, sizeof s);
    s.par.dim = 2;
    s.par.h = 0.013;
    s.par.R = 2 * s.par.h;
    kern_init(&s.par.k, KERN_CUBIC, 2, s.par.h);
    boundary_set b;
    boundary_init(&b, 2);
    /* left slope (-0.3, 0.9) -> (0, 0), right slope (0, 0) -> (0.3, 0.9): normals (-dy, dx)
     * point into the V */
    boundary_add_vertex(&b, -0.3, 0.9, 0);
    boundary_add_vertex(&b, 0, 0, 0);
    boundary_add_vertex(&b, 0.3, 0.9, 0);
    double vel[3] = {0, 0, 0};
    boundary_add_face(&b, (int32_t[]){0, 1}, 2, 0, vel, 0);
    boundary_add_face(&b, (int32_t[]){1, 2}, 2, 0, vel, 0);
    assert_int_equal(sab_init(&s.sa.sab, &s.par.k, 0), 0);
    assert_int_equal(sab_set_faces(&s.sa.sab, &b), 0);
    s.bnd = b;
    s.sa.refresh = 0.1; /* no shortcut by the terms' dmin: every move is tested */
    bt_of[0] = &terms;
    s.sa.bt_of = bt_of;
    cells_grid *g = &s.grid;
    g->dim = 2;
    for (int a = 0; a < 3; a++) {
        g->n[a] = 1;
        g->lo[a] = -1;
        g->inv_cs[a] = 0.1;
    }
    fstart[0] = 0;
    fstart[1] = 2;
    fidx[0] = 0;
    fidx[1] = 1;
    g->fstart = fstart;
    g->fidx = fidx;
    s.ps.n = 1;
    s.ps.dim = 2;
    s.ps.x[0] = px, s.ps.x[1] = py, s.ps.x[2] = pz;
    s.ps.v[0] = vx, s.ps.v[1] = vy, s.ps.v[2] = vz;
}

static void v_teardown(void) {
    sab_free(&s.sa.sab);
    boundary_free(&s.bnd);
}

/* moves the particle from a with velocity v to b; returns the reflections */
static long move(const double a[3], double b[3], const double v[2]) {
    px[0] = a[0], py[0] = a[1], pz[0] = 0;
    vx[0] = v[0], vy[0] = v[1];
    const double *const xfrom[3] = {px, py, pz};
    return wall_sa_move(&s, 0, xfrom, a, b, 0);
}

static int inside_v(const double b[3]) { return b[1] >= 3 * fabs(b[0]) - 1e-12; }

/* A move into the V's tip crosses the right face; the mirror across it lands behind the left
 * face, and the second pass mirrors it back in. */
static void test_concave_corner(void **state) {
    (void)state;
    v_setup();
    const double a[3] = {0, 0.05, 0}, v[2] = {0.2, -0.8};
    double b[3] = {0.02, -0.03, 0};
    long r = move(a, b, v);
    assert_true(r >= 2);
    assert_true(inside_v(b));
    v_teardown();
}

/* A single crossing of one slope is mirrored once, the normal velocity reversed. */
static void test_one_face(void **state) {
    (void)state;
    v_setup();
    const double a[3] = {0.1, 0.4, 0}, v[2] = {1, 0};
    double b[3] = {0.2, 0.4, 0}; /* behind the right slope (y < 3 x) */
    assert_int_equal(move(a, b, v), 1);
    assert_true(inside_v(b));
    /* the right face's normal is (-3, 1) / sqrt(10): vn = -3 / sqrt(10) reversed */
    double n[2] = {-3 / sqrt(10), 1 / sqrt(10)};
    assert_true(vx[0] * n[0] + vy[0] * n[1] > 0);
    assert_float_equal(hypot(vx[0], vy[0]), 1, 1e-12);
    v_teardown();
}

/* A particle behind the right face returning into the V is not mirrored behind it again. */
static void test_return_from_behind(void **state) {
    (void)state;
    v_setup();
    const double a[3] = {0.2, 0.4, 0}, v[2] = {-1, 0};
    double b[3] = {0.1, 0.4, 0};
    assert_int_equal(move(a, b, v), 0);
    assert_float_equal(b[0], 0.1, 0);
    assert_float_equal(b[1], 0.4, 0);
    assert_float_equal(vx[0], -1, 0);
    v_teardown();
}

int main(void) {
    log_init("test_wall_move");
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_concave_corner),
        cmocka_unit_test(test_one_face),
        cmocka_unit_test(test_return_from_behind),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
