/* Unit tests of the solver's inlets and outlets (stages/solve/inout.c) with known answers: the
 * hydrograph's discharge and volume (linear between rows, constant beyond), the wet lattice of a
 * 2D segment and of 3D polygons, the hydrostatic layer volume, the schedule of the layers and the
 * outlet's removal with its count and volume. */
#include "../../stages/solve/check.c"
#include "../../stages/solve/inout.c"
#include "../../stages/solve/balance.c" /* what the boundary method needs */
#include "../../stages/solve/cells.c"
#include "../../stages/solve/visibility.c"
#include "../../stages/solve/wall.c"
#include "../../stages/solve/wall_sa.c"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

static solver s; /* big */

/* a 2D (or 3D) solver with the given spacing and the domain box [-1, 2] on every axis */
static void solver_init(int dim, double dx) {
    part_free(&s.ps);
    memset(&s, 0, sizeof s);
    s.case_path = "case.ini";
    s.par.dim = dim;
    s.par.vert = dim - 1;
    s.par.dx = dx;
    s.par.R = 2.6 * dx;
    s.par.rho0 = 1000;
    s.par.c0 = 20;
    s.par.g[dim - 1] = -9.81;
    s.par.t_end = 4;
    for (int a = 0; a < dim; a++) {
        s.grid.lo[a] = -1;
        s.grid.hi[a] = 2;
    }
    part_alloc(&s.ps, dim, 0);
}

/* Q of a triangle (0 at 0 s, 0.06 at 1 s, 0 at 2 s), its volume int_0^t Q dt */
static void test_hydrograph(void **state) {
    (void)state;
    inout_inlet in = {0};
    double row[3][2] = {{0, 0}, {1, 0.06}, {2, 0}};
    int last = 0;
    for (int k = 0; k < 3; k++) assert_int_equal(inout_hydro_add(&in, "q.csv", k + 1, row[k], &last), 0);
    assert_int_equal(inout_hydro_integral(&in), 0);
    assert_true(fabs(inout_discharge(&in, 0.5) - 0.03) < 1e-15);
    assert_true(fabs(inout_discharge(&in, 1.5) - 0.03) < 1e-15);
    assert_true(inout_discharge(&in, 3) == 0 && inout_discharge(&in, -1) == 0);
    assert_true(fabs(inout_volume_at(&in, 0.5) - 0.0075) < 1e-15);
    assert_true(fabs(inout_volume_at(&in, 1) - 0.03) < 1e-15);
    assert_true(fabs(inout_volume_at(&in, 1.5) - 0.0525) < 1e-15);
    assert_true(fabs(inout_volume_at(&in, 5) - 0.06) < 1e-15);
    /* a time that does not increase, a negative discharge */
    double bad_t[2] = {2, 0.01}, bad_q[2] = {3, -0.01};
    assert_int_equal(inout_hydro_add(&in, "q.csv", 4, bad_t, &last), -1);
    assert_int_equal(inout_hydro_add(&in, "q.csv", 4, bad_q, &last), -1);
    /* rows start at 10 s: constant before them, and V(0) = 0 */
    inout_inlet late = {0};
    double r2[2][2] = {{10, 0.5}, {20, 1.5}};
    for (int k = 0; k < 2; k++) assert_int_equal(inout_hydro_add(&late, "q.csv", k + 1, r2[k], &last), 0);
    assert_int_equal(inout_hydro_integral(&late), 0);
    assert_true(fabs(inout_volume_at(&late, 10) - 5) < 1e-12);
    assert_true(fabs(inout_volume_at(&late, 20) - 15) < 1e-12);
    inout_inlet_release(&in);
    inout_inlet_release(&late);
}

/* 2D: a wall's segment 0 .. 0.3 at dx 0.01 with level 0.1: 10 wet points at 0.005 .. 0.095, the
 * normal towards the box's middle, the layer's volume sum m/rho0 = sum rho/rho0 dx^2; of the
 * frontiers (the wall 0 .. 0.5 behind the section, the bed), the wall moves at the inflow's speed */
static void test_lattice_2d(void **state) {
    (void)state;
    solver_init(2, 0.01);
    boundary_init(&s.bnd, 2);
    double zero[3] = {0, 0, 0};
    int32_t wall[2] = {boundary_add_vertex(&s.bnd, 0, 0.5, 0), boundary_add_vertex(&s.bnd, 0, 0, 0)};
    int32_t bed[2] = {wall[1], boundary_add_vertex(&s.bnd, 1, 0, 0)};
    boundary_add_face(&s.bnd, wall, 2, 0, zero, 0);
    boundary_add_face(&s.bnd, bed, 2, 0, zero, 0);
    case_inlet c = {.name = "up", .line = 7, .ncoords = 4, .coords = {0, 0, 0, 0.3},
                    .law = CASE_INLET_VELOCITY, .velocity = 0.5, .has_level = 1, .level = 0.1};
    inout_inlet in = {0};
    assert_int_equal(inout_inlet_setup(&s, &in, &c), 0);
    assert_int_equal(in.nlat, 10);
    assert_true(fabs(in.lat[1] - 0.005) < 1e-12 && fabs(in.lat[3 * 9 + 1] - 0.095) < 1e-12);
    assert_true(in.sec.n[0] == 1 && in.sec.n[1] == 0);
    double v = 0;
    for (int k = 0; k < 10; k++) v += (1 + 9.81 * (0.1 - in.lat[3 * k + 1]) / 400) * 1e-4;
    assert_true(fabs(in.vlayer - v) < 1e-15);
    assert_true(fabs(inout_discharge(&in, 1) - 0.5 * v / 0.01) < 1e-15);
    assert_int_equal(in.nface, 1);
    assert_int_equal(in.face[0], 0);
    assert_true(fabs(s.bnd.vel[0] - 0.5) < 1e-15 && s.bnd.vel[1] == 0 && s.bnd.vel[3] == 0);
    /* the same segment at x = -1.5: outside the box */
    inout_inlet out = {0};
    c.coords[0] = c.coords[2] = -1.5;
    assert_int_equal(inout_inlet_setup(&s, &out, &c), -1);
    inout_inlet_release(&in);
    inout_inlet_release(&out);
    boundary_free(&s.bnd);
}

/* 3D: a rectangle 0.1 x 0.06 in the plane x = 0 (dx 0.02: 5 x 3 points) and a triangle with legs
 * 0.1 in the plane z = 0 (the points of a 5 x 5 lattice inside it) */
static void test_lattice_3d(void **state) {
    (void)state;
    solver_init(3, 0.02);
    case_inlet c = {.name = "up", .line = 7, .ncoords = 12,
                    .coords = {0, 0, 0, 0, 0.1, 0, 0, 0.1, 0.06, 0, 0, 0.06},
                    .law = CASE_INLET_VELOCITY, .velocity = 0.4};
    inout_inlet in = {0};
    assert_int_equal(inout_inlet_setup(&s, &in, &c), 0);
    assert_int_equal(in.nlat, 15);
    assert_true(in.sec.n[0] == 1);
    inout_inlet tri = {0};
    case_inlet t = {.name = "rain", .line = 9, .ncoords = 9,
                    .coords = {0.5, 0.5, 1, 0.6, 0.5, 1, 0.5, 0.6, 1},
                    .law = CASE_INLET_VELOCITY, .velocity = 0.4, .direction = {0, 0, -1}};
    assert_int_equal(inout_inlet_setup(&s, &tri, &t), 0);
    assert_int_equal(tri.nlat, 15); /* u + w <= 0.1 on the lattice (i + 1/2) 0.02: 5+4+3+2+1 */
    assert_true(tri.sec.n[2] == -1);
    inout_inlet_release(&in);
    inout_inlet_release(&tri);
}

/* The layers come on schedule (one per V_layer of int Q dt), with fresh ids, and an outlet
 * removes the particles past it, counting them. */
static void test_layers_and_outlet(void **state) {
    (void)state;
    solver_init(2, 0.01);
    s.cs.ninlets = s.cs.noutlets = 1;
    s.cs.flow_interval = 1;
    s.cs.inlets[0] = (case_inlet){.name = "up", .line = 7, .ncoords = 4, .coords = {0, 0, 0, 0.05},
                                   .law = CASE_INLET_VELOCITY, .velocity = 0.5};
    s.cs.outlets[0] = (case_outlet){.name = "down", .line = 9, .ncoords = 4,
                                     .coords = {1, 0, 1, 0.3}};
    s.ps.n = 0;
    s.n_ids = 0;
    assert_int_equal(inout_setup(&s), 0);
    const inout_inlet *in = &s.inout->in[0];
    assert_int_equal(in->nlat, 5);
    size_t room = s.n_ids; /* 4 s at 0.5 m/s: 200 layers, 2 spare */
    assert_int_equal(room, 5 * 202);
    s.t = 0.0401; /* 2 layers of 0.01 m at 0.5 m/s, the second 0.00005 m past its place */
    inout_step(&s);
    assert_int_equal(s.ps.n, 10);
    assert_int_equal(s.ps.id[9], 9);
    assert_true(fabs(s.ps.x[0][0] - (0.005 + 0.01005)) < 1e-12);
    assert_true(fabs(s.ps.x[0][5] - (0.005 + 0.00005)) < 1e-12);
    /* move the first layer past the outlet: it goes, with its volume */
    for (int k = 0; k < 5; k++) s.ps.x[0][k] = 1.001;
    inout_step(&s);
    assert_int_equal(s.ps.n, 5);
    assert_int_equal(s.inout->out[0].count, 5);
    assert_true(fabs(s.inout->out[0].volume - s.inout->in[0].volume / 2) < 1e-15);
    assert_int_equal(s.ps.id[0], 5);
    inout_free(&s);
}

int main(void) {
    log_init("test");
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hydrograph),
        cmocka_unit_test(test_lattice_2d),
        cmocka_unit_test(test_lattice_3d),
        cmocka_unit_test(test_layers_and_outlet),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    part_free(&s.ps);
    return rc;
}
