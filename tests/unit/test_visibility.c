/* Unit tests of the pair loop's wall visibility (stages/solve/visibility.h, visibility.c): the
 * mask of a particle over candidates around a 2D segment and a 3D quad, faces taken from a real
 * boundary set the way the pair loop takes them (relative to a cell centre, float32); the
 * two-sided face list (noted from both sides: listed once; from one side: not listed); and the
 * SA terms of a particle beside a wall thinner than R, which count everything behind the
 * wall's near face as solid (the rule's other half). */
#include "../../stages/solve/visibility.c"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "../../stages/solve/balance.c" /* what cells.c needs, without the rest of the solver */
#include "../../stages/solve/cells.c"

static solver s; /* big */

/* s with the faces of b (dim 2 or 3, R = 2h, h = 0.013) */
static void vis_setup(boundary_set *b, int dim) {
    memset(&s, 0, sizeof s);
    s.par.dim = dim;
    s.par.h = 0.013;
    s.par.R = 2 * s.par.h;
    kern_init(&s.par.k, KERN_CUBIC, dim, s.par.h);
    assert_int_equal(sab_init(&s.sa.sab, &s.par.k, 0), 0);
    assert_int_equal(sab_set_faces(&s.sa.sab, b), 0);
    s.bnd = *b;
}

static void vis_teardown(void) {
    sab_free(&s.sa.sab);
    boundary_free(&s.bnd);
}

/* the mask of xi over the candidates xs[0 .. n) (absolute positions) against faces fl[0 .. nfl),
 * everything relative to xc as in the pair loop */
static void mask_of(const int32_t *fl, int nfl, const double xc[3], const double xi[3],
                    const double (*xs)[3], int n, float *K) {
    vis_face fc[8];
    float X[16], Y[16], Z[16], xr[3];
    for (int k = 0; k < nfl; k++) vis_face_load(&s, (size_t)fl[k], xc, fc + k);
    for (int a = 0; a < 3; a++) xr[a] = (float)(xi[a] - xc[a]);
    for (int j = 0; j < n; j++) {
        X[j] = (float)(xs[j][0] - xc[0]);
        Y[j] = (float)(xs[j][1] - xc[1]);
        Z[j] = (float)(xs[j][2] - xc[2]);
    }
    vis_mask(fc, nfl, xr, X, Y, Z, (size_t)n, s.par.dim, K);
}

/* A wall 0.01 thick, 0.6 high at x = 0.5 .. 0.51 (its two sides and top), seen from x = 0.49. */
static void test_mask_thin_wall_2d(void **state) {
    (void)state;
    boundary_set b;
    boundary_init(&b, 2);
    double pts[4][2] = {{0.5, 0}, {0.5, 0.6}, {0.51, 0.6}, {0.51, 0}};
    for (int k = 0; k < 4; k++) boundary_add_vertex(&b, pts[k][0], pts[k][1], 0);
    double vel[3] = {0, 0, 0};
    for (int k = 0; k < 3; k++) boundary_add_face(&b, (int32_t[]){k, k + 1}, 2, 0, vel, 0);
    vis_setup(&b, 2);
    const int32_t fl[3] = {0, 1, 2};
    const double xc[3] = {0.47, 0.31, 0}, xi[3] = {0.49, 0.3, 0};
    const double xs[][3] = {
        {0.52, 0.3, 0},   /* straight through: hidden */
        {0.48, 0.31, 0},  /* same side: seen */
        {0.49, 0.3, 0},   /* itself: seen */
        {0.5, 0.3, 0},    /* on the near face's plane: not strictly behind, seen */
        {0.515, 0.31, 0}, /* just past the far face: hidden */
        {0.505, 0.3, 0},  /* inside the wall: hidden by the near face */
    };
    float K[6];
    mask_of(fl, 3, xc, xi, xs, 6, K);
    const float want[6] = {0, 1, 1, 1, 0, 0};
    for (int j = 0; j < 6; j++) assert_float_equal(K[j], want[j], 0);
    /* over the top: from (0.49, 0.59) to (0.52, 0.65) the segment passes x = 0.5 at y = 0.61,
     * above the wall; to (0.52, 0.6) it cuts the wall */
    const double xt[3] = {0.49, 0.59, 0}, ct[3] = {0.47, 0.57, 0};
    const double ys[][3] = {{0.52, 0.65, 0}, {0.52, 0.6, 0}};
    mask_of(fl, 3, ct, xt, ys, 2, K);
    assert_float_equal(K[0], 1, 0);
    assert_float_equal(K[1], 0, 0);
    /* no faces: everything seen */
    mask_of(fl, 0, xc, xi, xs, 6, K);
    for (int j = 0; j < 6; j++) assert_float_equal(K[j], 1, 0);
    vis_teardown();
}

/* A unit square at z = 0 (one face, a baffle), seen from just above its middle and near an edge */
static void test_mask_quad_3d(void **state) {
    (void)state;
    boundary_set b;
    boundary_init(&b, 3);
    boundary_add_vertex(&b, 0, 0, 0);
    boundary_add_vertex(&b, 1, 0, 0);
    boundary_add_vertex(&b, 1, 1, 0);
    boundary_add_vertex(&b, 0, 1, 0);
    double vel[3] = {0, 0, 0};
    boundary_add_face(&b, (int32_t[]){0, 1, 2, 3}, 4, 0, vel, 0);
    vis_setup(&b, 3);
    const int32_t fl[1] = {0};
    const double xc[3] = {0.99, 0.5, 0.02}, xi[3] = {0.99, 0.5, 0.005};
    const double xs[][3] = {
        {0.99, 0.5, -0.005},  /* below, through the face: hidden */
        {1.01, 0.5, -0.005},  /* crossing at x = 1 (the edge): hidden */
        {1.02, 0.5, -0.005},  /* crossing at x = 1.005, off the face: seen */
        {1.0, 0.49, 0.01},    /* above: seen */
        {0.98, 0.51, -0.002}, /* below: hidden */
    };
    float K[5];
    mask_of(fl, 1, xc, xi, xs, 5, K);
    const float want[5] = {0, 0, 1, 1, 0};
    for (int j = 0; j < 5; j++) assert_float_equal(K[j], want[j], 0);
    vis_teardown();
}

/* A face noted from both sides is listed once; one noted from one side only is not; a new
 * evaluation starts with none. */
static void test_two_sided_list(void **state) {
    (void)state;
    sol_vis *v = &s.vis;
    memset(&s, 0, sizeof s);
    _Atomic uint32_t seen[8] = {0}, listed[4] = {0};
    int32_t two[4] = {0};
    v->seen = seen;
    v->listed = listed;
    v->two = two;
    v->now = 1;
    vis_seen_note(v, 0, 1);
    vis_seen_note(v, 0, 1);
    vis_seen_note(v, 1, -1);
    vis_seen_note(v, 0, 0); /* on the plane: no side */
    assert_int_equal(atomic_load(&v->ntwo), 0);
    vis_seen_note(v, 1, 1);
    vis_seen_note(v, 1, -1);
    vis_seen_note(v, 1, 1);
    assert_int_equal(atomic_load(&v->ntwo), 1);
    assert_int_equal(two[0], 1);
    assert_true(vis_two_sided(v, 1) && !vis_two_sided(v, 0));
    v->now = 2; /* vis_begin without a solver */
    atomic_store(&v->ntwo, 0);
    assert_false(vis_two_sided(v, 1));
    vis_seen_note(v, 0, -1);
    assert_int_equal(atomic_load(&v->ntwo), 0); /* its + side was seen in the last one */
    memset(v, 0, sizeof *v);
}

/* Beside a wall 0.5 dx thick (dx = 0.01, R = 0.026) the far face is within R too; the SA terms
 * equal those of the near face alone, a long wall whose back is all solid. */
static void test_sa_thin_wall_2d(void **state) {
    (void)state;
    boundary_set b;
    boundary_init(&b, 2);
    double pts[4][2] = {{0.5, -1}, {0.5, 1}, {0.505, 1}, {0.505, -1}};
    for (int k = 0; k < 4; k++) boundary_add_vertex(&b, pts[k][0], pts[k][1], 0);
    double vel[3] = {0, 0, 0};
    for (int k = 0; k < 3; k++) boundary_add_face(&b, (int32_t[]){k, k + 1}, 2, 0, vel, 0);
    vis_setup(&b, 2);
    const int32_t all[3] = {0, 1, 2}, near[1] = {0};
    for (double d = 0.002; d < 0.026; d += 0.004) {
        double x0[3] = {0.5 - d, 0, 0};
        sab_terms tw, t1;
        assert_true(sab_compute(&s.sa.sab, x0, all, 3, &tw) != SAB_NONE);
        assert_true(sab_compute(&s.sa.sab, x0, near, 1, &t1) != SAB_NONE);
        /* the sweep against the plane tables: their quadratures differ by ~1e-4 (gv ~ 1/h) */
        double sc = 1 / s.par.h;
        assert_true(fabs(tw.gamma - t1.gamma) < 1e-3);
        assert_true(fabs(tw.gv[0] - t1.gv[0]) < 1e-3 * sc);
        assert_true(fabs(tw.gv[1]) < 1e-3 * sc);
    }
    vis_teardown();
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mask_thin_wall_2d),
        cmocka_unit_test(test_mask_quad_3d),
        cmocka_unit_test(test_two_sided_list),
        cmocka_unit_test(test_sa_thin_wall_2d),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
