/* Unit tests of the solver's flood grids and flow-rate sections (stages/solve/flood.c,
 * monitors.c) on particle sets with known answers: depth (the water volume over the column's
 * area), q, speed, maxima, arrival and wet duration of a column; the spray filter; the depth of a
 * still layer at several dx and of a sheet thinner than dx; signed section crossings and Q. */
#include "../../stages/solve/flood.c"
#include "../../stages/solve/monitors.c"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <unistd.h>

#include "test_util.h"

static char scene[128];
static ter_grid terrain; /* the scene's terrain, read back once (s.terrain in each test) */
static solver s; /* big */

static void free_solver(void) {
    flood_free(&s);
    monitor_free(&s);
    part_free(&s.ps);
}

/* a flat scene: 4 x 3 cells of 10 m at z = 0, map corner (1000, 2000), origin there */
static int setup(void **state) {
    (void)state;
    log_init("test");
    if (tmpdir_make("flood")) return -1;
    path_in(scene, sizeof scene, "scene.h5");
    double gt[6] = {1000, 10, 0, 2030, 0, -10}, origin[3] = {1000, 2000, 0};
    if (write_test_scene(scene, 4, 3, gt, NULL, origin) || scene_read_terrain(scene, &terrain))
        return -1;
    return 0;
}


static int teardown(void **state) {
    ter_free(&terrain);
    return tmpdir_teardown(state);
}

/* the solver fields flood.c reads, n particles at rest in column (row 1, col 1) */
static void make_solver(size_t n, int spray) {
    memset(&s, 0, sizeof s);
    case_defaults(&s.cs);
    case_set_dim(&s.cs, 3);
    s.cs.terrain.line = 1;
    s.cs.t_end = 10;
    s.cs.outputs.threshold = 0.05;
    s.cs.outputs.grid_interval = 1;
    s.cs.outputs.spray_filter = spray;
    s.par.dim = 3;
    s.par.dx = 1;
    s.par.h = 1.3;
    s.par.R = 2.6;
    s.par.rho0 = 1000;
    kern_init(&s.par.k, KERN_CUBIC, 3, s.par.h);
    assert_int_equal(part_alloc(&s.ps, 3, n), 0);
    s.ps.n = n;
    s.n_ids = n;
    for (size_t i = 0; i < n; i++) {
        s.ps.x[0][i] = 15;
        s.ps.x[1][i] = 15; /* map y 2015: row 1 */
        s.ps.x[2][i] = 0.5 + (double)i;
        s.ps.v[0][i] = 2;
        s.ps.rho[i] = 1000;
        s.ps.mass[i] = 1000; /* V = 1 m3 */
        s.ps.id[i] = (int32_t)i;
    }
    s.terrain = &terrain;
    assert_int_equal(flood_setup(&s), 0);
    return;
}

static void test_column(void **state) {
    (void)state;
    make_solver(3, 0);
    s.flood->threshold = 0.02;
    grd_set *g = &s.flood->g;
    assert_int_equal(g->nx, 4);
    assert_int_equal(g->ny, 3);
    size_t c = 1 * 4 + 1;
    s.t = 1;
    s.dt = 0.1;
    flood_step(&s);
    /* depth = 3 m3 of water over the 100 m2 column; q = 3 particles x 2 m/s x 1 m3 / 100 m2;
     * the level = terrain 0 + depth */
    assert_true(fabs(g->field[GRD_MAX_DEPTH][c] - 0.03) < 1e-12);
    assert_true(fabs(g->field[GRD_MAX_LEVEL][c] - 0.03) < 1e-12);
    assert_true(fabs(g->field[GRD_MAX_Q][c] - 0.06) < 1e-12);
    assert_true(fabs(g->field[GRD_MAX_SPEED][c] - 2) < 1e-12);
    assert_true(fabs(g->field[GRD_ARRIVAL][c] - 1) < 1e-12);
    assert_true(fabs(g->field[GRD_T_MAX_DEPTH][c] - 1) < 1e-12);
    assert_true(fabs(g->field[GRD_WET_DURATION][c] - 0.1) < 1e-12);
    assert_true(fabs(g->field[GRD_MAX_HAZARD][c] - grd_hazard_rating(0.03, 0.06)) < 1e-12);
    assert_true(g->field[GRD_MAX_DEPTH][0] == 0 && isnan(g->field[GRD_ARRIVAL][0]));
    assert_int_equal(g->nt, 1); /* the series starts at the first step */
    assert_true(fabs(g->depth[c] - 0.03) < 1e-6 && fabs(g->qx[c] - 0.06) < 1e-6);
    /* a shallower later step keeps the maxima and adds no wet time below the threshold */
    s.ps.n = 1;
    s.t = 1.5;
    flood_step(&s);
    assert_true(fabs(g->field[GRD_MAX_DEPTH][c] - 0.03) < 1e-12);
    assert_true(fabs(g->field[GRD_T_MAX_DEPTH][c] - 1) < 1e-12);
    assert_true(fabs(g->field[GRD_WET_DURATION][c] - 0.1) < 1e-12);
    assert_int_equal(g->nt, 1); /* next series time is 1 + grid_interval */
    s.t = 2;
    flood_step(&s);
    assert_int_equal(g->nt, 2);
    assert_true(fabs(g->depth[g->nx * g->ny + c] - 0.01) < 1e-6);
    /* written and read back */
    s.run_dir = tmpdir;
    s.case_path = scene;
    s.part_path = scene;
    assert_int_equal(flood_write(&s), 0);
    grd_set r;
    char path[160];
    path_in(path, sizeof path, "grids.h5");
    assert_int_equal(grd_read_file(path, &r), 0);
    assert_true(fabs(r.field[GRD_MAX_DEPTH][c] - 0.03) < 1e-12 && r.nt == 2);
    grd_free(&r);
    unlink(path);
    free_solver();
}

/* a drop flying 20 m above the column: counted without the filter, not with it */
static void test_spray_filter(void **state) {
    (void)state;
    for (int spray = 0; spray < 2; spray++) {
        make_solver(4, spray);
        s.ps.x[2][3] = 20;
        s.t = 1;
        s.dt = 0.1;
        flood_step(&s);
        double d = s.flood->g.field[GRD_MAX_DEPTH][5];
        assert_true(fabs(d - (spray ? 0.03 : 0.04)) < 1e-12);
        free_solver();
    }
}

/* min_particles = 2: a lone particle leaves its column dry; two make it wet */
static void test_min_particles(void **state) {
    (void)state;
    make_solver(2, 0);
    s.flood->min_particles = 2;
    s.flood->threshold = 0.01;
    s.ps.x[0][1] = 25; /* the second particle in the next column (col 2) */
    s.t = 1;
    s.dt = 0.1;
    flood_step(&s);
    const grd_set *g = &s.flood->g;
    assert_true(g->field[GRD_MAX_DEPTH][5] == 0 && isnan(g->field[GRD_ARRIVAL][5]));
    assert_true(g->field[GRD_MAX_DEPTH][6] == 0 && g->field[GRD_MAX_Q][6] == 0);
    s.ps.x[0][1] = 15; /* both in col 1 */
    s.t = 1.1;
    flood_step(&s);
    assert_true(fabs(g->field[GRD_MAX_DEPTH][5] - 0.02) < 1e-12);
    assert_true(fabs(g->field[GRD_ARRIVAL][5] - 1.1) < 1e-12);
    free_solver();
}

/* A layer over the whole 40 x 30 m grid: `layers` particles of volume dx^3 stacked in every
 * plan lattice point (i + 1/2) sp, (j + 1/2) sp, each moved by up to +-jitter sp in plan (a
 * fixed pseudo-random sequence). Its depth is layers dx^3 / sp^2. */
static void make_layer(double dx, double sp, int layers, double jitter) {
    size_t nx = (size_t)(40 / sp), ny = (size_t)(30 / sp), n = nx * ny * (size_t)layers, k = 0;
    make_solver(n, 0);
    flood_free(&s);
    s.par.dx = dx;
    s.par.h = 1.3 * dx;
    s.par.R = 2.6 * dx;
    uint32_t rnd = 12345;
    for (size_t i = 0; i < nx; i++)
        for (size_t j = 0; j < ny; j++)
            for (int l = 0; l < layers; l++, k++) {
                double u[2];
                for (int a = 0; a < 2; a++) {
                    rnd = rnd * 1664525u + 1013904223u;
                    u[a] = jitter * (2.0 * rnd / 4294967296.0 - 1);
                }
                s.ps.x[0][k] = ((double)i + 0.5 + u[0]) * sp;
                s.ps.x[1][k] = ((double)j + 0.5 + u[1]) * sp;
                s.ps.x[2][k] = (l + 0.5) * dx;
                s.ps.mass[k] = 1000 * dx * dx * dx;
            }
    s.terrain = &terrain;
    assert_int_equal(flood_setup(&s), 0);
}

/* The depth of a still layer is its volume per area at any dx and any cell size against dx: a
 * lattice 3 dx deep at dx = 1, 3 and 4 m (cells of 10 m hold 10, 3 1/3 and 2 1/2 columns)
 * reads 3 dx in the inner cells exactly; a sheet thinner than dx (one layer at spacing 2 dx:
 * dx / 4), moved by up to 0.3 of its spacing, reads dx / 4 within 3 % in the cells; monitor
 * points read the column holding them. */
static void test_layer_depth(void **state) {
    (void)state;
    const double dxs[3] = {1, 3, 4};
    for (int q = 0; q < 3; q++) {
        make_layer(dxs[q], dxs[q], 3, 0);
        s.t = 1;
        s.dt = 0.1;
        flood_step(&s);
        for (size_t c = 5; c <= 6; c++)
            assert_true(fabs(s.flood->g.field[GRD_MAX_DEPTH][c] - 3 * dxs[q]) < 1e-9 * dxs[q]);
        free_solver();
    }
    make_layer(1, 2, 1, 0.3);
    s.t = 1;
    s.dt = 0.1;
    flood_step(&s);
    for (size_t c = 5; c <= 6; c++) {
        double d = s.flood->g.field[GRD_MAX_DEPTH][c];
        print_message("sheet 2 dx apart, cell %zu: depth %.4f m (dx / 4 = 0.25 m, %+.2f %%)\n", c, d,
                      100 * (d / 0.25 - 1));
        assert_true(fabs(d - 0.25) < 0.03 * 0.25);
    }
    /* a monitor point reads the depth of the column holding it, the level 0 + that depth */
    struct monitor_state m;
    memset(&m, 0, sizeof m);
    double pt[3][3] = {{15, 15, NAN}, {21.3, 14.1, NAN}, {25.5, 17, NAN}}, zt[3] = {0, 0, 0};
    size_t cell[3] = {5, 6, 6};
    m.np = 3;
    m.pt = pt;
    m.zt = zt;
    m.t = &terrain;
    for (size_t k = 0; k < m.np; k++) {
        double out[MON_NVAL];
        mon_sample(&s, &m, k, out);
        assert_true(out[1] == s.flood->g.field[GRD_MAX_DEPTH][cell[k]]);
        assert_true(fabs(out[0] - out[1]) < 1e-12);
    }
    free_solver();
}

/* one section from (30, 40) to (30, 0) (local): its left is +x. Moves across it count +V / -V;
 * moves that stop short or pass beyond its end do not. */
static void test_section_crossings(void **state) {
    (void)state;
    make_solver(3, 0);
    struct monitor_state *m = calloc(1, sizeof *m);
    s.monitor = m;
    m->nsec = 1;
    m->sec = calloc(1, sizeof *m->sec);
    snprintf(m->sec[0].name, sizeof m->sec[0].name, "x30");
    m->sec[0].seg = malloc(4 * sizeof(double));
    double seg[4] = {30, 40, 30, 0};
    memcpy(m->sec[0].seg, seg, sizeof seg);
    m->sec[0].nseg = 1;
    m->sec[0].lo[0] = m->sec[0].hi[0] = 30;
    m->sec[0].lo[1] = 0;
    m->sec[0].hi[1] = 40;
    m->xprev = calloc(2 * 3, sizeof(double));
    m->have_prev = calloc(3, 1);
    m->interval = 1;
    double from[3][2] = {{29, 10}, {31, 20}, {29, 45}}, to[3][2] = {{31, 10}, {29, 20}, {31, 45}};
    for (int i = 0; i < 3; i++) {
        s.ps.x[0][i] = from[i][0];
        s.ps.x[1][i] = from[i][1];
    }
    s.t = 0;
    mon_count_crossings(&s, m); /* records the first positions */
    assert_true(m->sec[0].vol_interval == 0);
    for (int i = 0; i < 3; i++) {
        s.ps.x[0][i] = to[i][0];
        s.ps.x[1][i] = to[i][1];
    }
    s.ps.mass[0] = 2000; /* 2 m3 east, 1 m3 west, one beyond the end */
    mon_count_crossings(&s, m);
    assert_true(fabs(m->sec[0].vol_interval - 1) < 1e-12);
    s.t = 0.5;
    m->last = 0;
    assert_int_equal(mon_record(&s, m), 0);
    assert_true(fabs(m->q[0] - 2) < 1e-12);   /* 1 m3 in 0.5 s */
    assert_true(fabs(m->vol[0] - 1) < 1e-12);
    /* back across: -2 m3 + 1 m3 */
    for (int i = 0; i < 3; i++) s.ps.x[0][i] = from[i][0];
    mon_count_crossings(&s, m);
    s.t = 1;
    assert_int_equal(mon_record(&s, m), 0);
    assert_true(fabs(m->vol[1] - 0) < 1e-12 && fabs(m->q[1] + 2) < 1e-12);
    free_solver();
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_column),
        cmocka_unit_test(test_spray_filter),
        cmocka_unit_test(test_min_particles),
        cmocka_unit_test(test_layer_depth),
        cmocka_unit_test(test_section_crossings),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
