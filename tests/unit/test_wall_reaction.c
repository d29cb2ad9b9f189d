/* Unit tests of SPHERA's elastic wall reaction (wall_sa_reaction in
 * stages/solve/wall_sa_inline.h): a particle closer than dx/4 to its nearest face and
 * approaching it is pushed off along the face's normal with a = -k c0^2 ln((h + z - dx/4) / h)
 * / h; one receding, or farther than dx/4, gets nothing; one on the face's other side is pushed
 * away on that side; past the face's end the distance and the push are from the end. The face is the 2D floor y = 0 from x = -1 to 1, the fluid above. */
#include "../../stages/solve/wall.h"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <string.h>

static solver s; /* big */
static sab_terms terms;
static double px[1], py[1], pz[1];

enum { DX_CM = 10 };
static const double dx = DX_CM / 100.0, c0 = 20;

/* s with the floor face, one particle at height y, terms naming the floor as nearest face */
static void floor_setup(double k, double y) {
    memset(&s, 0, sizeof s);
    s.par.dim = 2;
    s.par.dx = dx;
    s.par.h = 1.3 * dx;
    s.par.c0 = c0;
    s.par.wall_reaction = k;
    boundary_set b;
    boundary_init(&b, 2);
    boundary_add_vertex(&b, 1, 0, 0);
    boundary_add_vertex(&b, -1, 0, 0);
    double vel[3] = {0, 0, 0};
    boundary_add_face(&b, (int32_t[]){1, 0}, 2, 0, vel, 0); /* (-1,0) -> (1,0): normal (0, 1) */
    kern_init(&s.par.k, KERN_CUBIC, 2, s.par.h);
    assert_int_equal(sab_init(&s.sa.sab, &s.par.k, 0), 0);
    assert_int_equal(sab_set_faces(&s.sa.sab, &b), 0);
    s.bnd = b;
    s.sa.react_k = k * c0 * c0 / s.par.h; /* as wall_sa.c sets it up */
    memset(&terms, 0, sizeof terms);
    terms.fmin = 0;
    terms.nmin[1] = 1;
    px[0] = 0.3, py[0] = y, pz[0] = 0;
    s.ps.n = 1;
    s.ps.dim = 2;
    s.ps.x[0] = px, s.ps.x[1] = py, s.ps.x[2] = pz;
}

static void floor_teardown(void) {
    sab_free(&s.sa.sab);
    boundary_free(&s.bnd);
}

/* the reaction on the particle at height y with velocity (u, v) */
static void reaction(double u, double v, double acc[3]) {
    const double vi[3] = {u, v, 0};
    acc[0] = acc[1] = acc[2] = 0;
    wall_sa_reaction(&s, 0, &terms, vi, 2, acc);
}

/* the formula at distance z (the docs' and SPHERA's) */
static double expected(double k, double z) {
    double h = 1.3 * dx, zmin = 0.25 * dx;
    return -k * c0 * c0 * log((h + z - zmin) / h) / h;
}

static void test_approaching_is_pushed_off(void **state) {
    (void)state;
    double acc[3];
    for (double z = 0; z < 0.25 * dx; z += 0.05 * dx) {
        floor_setup(1, z);
        reaction(3, -0.5, acc);
        assert_true(acc[1] > 0);
        assert_float_equal(acc[1], expected(1, z), 1e-9 * expected(1, 0));
        assert_float_equal(acc[0], 0, 0); /* along the normal only */
        floor_teardown();
    }
    /* at the face: k c0^2 ln(h / (h - dx/4)) / h, about 0.16 c0^2 / dx here */
    floor_setup(2, 0);
    reaction(0, -1, acc);
    assert_float_equal(acc[1], 2 * c0 * c0 * log(1.3 / 1.05) / (1.3 * dx), 1e-9 * acc[1]);
    floor_teardown();
}

static void test_receding_or_far_gets_nothing(void **state) {
    (void)state;
    double acc[3];
    floor_setup(1, 0.1 * dx);
    reaction(3, 0.5, acc); /* moving away */
    assert_float_equal(acc[1], 0, 0);
    reaction(3, 0, acc); /* sliding along it */
    assert_float_equal(acc[1], 0, 0);
    floor_teardown();
    floor_setup(1, 0.25 * dx); /* at dx/4: the reaction is zero there */
    reaction(0, -1, acc);
    assert_float_equal(acc[1], 0, 0);
    floor_teardown();
    floor_setup(1, 0.6 * dx);
    reaction(0, -1, acc);
    assert_float_equal(acc[1], 0, 0);
    floor_teardown();
}

/* on the face's other side (a thin wall seen from behind, or terms from before the particle
 * went round an edge): the same reaction, away from the face on that side */
static void test_behind_is_pushed_away_on_its_side(void **state) {
    (void)state;
    double acc[3];
    floor_setup(1, -0.1 * dx);
    reaction(0, 1, acc); /* approaching from below */
    assert_float_equal(acc[1], -expected(1, 0.1 * dx), 1e-9 * expected(1, 0));
    reaction(0, -1, acc); /* moving away downwards */
    assert_float_equal(acc[1], 0, 0);
    floor_teardown();
}

/* past the face's end: the distance to the end, not to the plane, and the push away from the end
 * (a particle beyond a ridge is not flung off a plane it is not over) */
static void test_past_the_edge(void **state) {
    (void)state;
    double acc[3];
    floor_setup(1, 0.1 * dx); /* 0.01 m above the plane ... */
    px[0] = 1 + 0.5 * dx;     /* ... but 0.05 m beyond the end (1, 0): 0.051 m from the face */
    reaction(-1, -1, acc);
    assert_float_equal(acc[0], 0, 0);
    assert_float_equal(acc[1], 0, 0);
    px[0] = 1 + 0.1 * dx; /* 0.01 m beyond it: 0.0141 m from the end, along (1, 1) / sqrt 2 */
    reaction(-1, -1, acc);
    double z = 0.1 * dx * sqrt(2);
    assert_float_equal(acc[0], expected(1, z) / sqrt(2), 1e-9 * expected(1, 0));
    assert_float_equal(acc[1], acc[0], 1e-9 * expected(1, 0));
    reaction(3, -1, acc); /* moving away from the end, though towards the plane */
    assert_float_equal(acc[0], 0, 0);
    assert_float_equal(acc[1], 0, 0);
    floor_teardown();
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_approaching_is_pushed_off),
        cmocka_unit_test(test_receding_or_far_gets_nothing),
        cmocka_unit_test(test_behind_is_pushed_away_on_its_side),
        cmocka_unit_test(test_past_the_edge),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
