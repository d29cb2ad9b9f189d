/* Unit tests of the solver's ground check (stages/solve/ground.c): on a sloping terrain read from
 * a scene file, particles above the surface, below it, over a NODATA cell and outside the grid;
 * the counts per snapshot, the run's maximum, the first time, and summary.txt's lines. */
#include "../../stages/solve/ground.c"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <unistd.h>

#include "scene.h"
#include "test_util.h"

static char scene[128];
static ter_grid terrain; /* the scene's terrain, read back (s.terrain in each test) */
static solver s; /* big */

/* 4 x 3 cells of 10 m, z = 0.1 X' (X' = map X - 1000: a 10 % slope rising east), cell (row 0,
 * col 3) NODATA; map corner (1000, 2000), the origin there and at z 5 */
static int setup(void **state) {
    (void)state;
    log_init("test");
    log_set_quiet(1);
    if (tmpdir_make("ground")) return -1;
    path_in(scene, sizeof scene, "scene.h5");
    double gt[6] = {1000, 10, 0, 2030, 0, -10}, origin[3] = {1000, 2000, 5}, z[12];
    for (size_t r = 0; r < 3; r++)
        for (size_t c = 0; c < 4; c++) z[r * 4 + c] = 0.1 * (10.0 * (double)c + 5);
    z[0 * 4 + 3] = NAN;
    if (write_test_scene(scene, 4, 3, gt, z, origin) || scene_read_terrain(scene, &terrain))
        return -1;
    return 0;
}

static int teardown(void **state) {
    ter_free(&terrain);
    return tmpdir_teardown(state);
}


/* particle i at local (x, y, z) */
static void put(size_t i, double x, double y, double z) {
    s.ps.x[0][i] = x;
    s.ps.x[1][i] = y;
    s.ps.x[2][i] = z;
    s.ps.id[i] = (int32_t)(100 + i);
    s.ps.kind[i] = PART_FLUID;
}

static void make_solver(void) {
    memset(&s, 0, sizeof s);
    case_defaults(&s.cs);
    case_set_dim(&s.cs, 3);
    s.cs.terrain.line = 1;
    s.par.dim = 3;
    assert_int_equal(part_alloc(&s.ps, 3, 5), 0);
    s.ps.n = 5;
    /* the surface at local x = 15 (map X 1015) is z 1.5 map, -3.5 local */
    put(0, 15, 15, -3.4);  /* 0.1 m above */
    put(1, 15, 15, -3.75); /* 0.25 m below */
    put(2, 15, 15, -4.5);  /* 1 m below: the deepest */
    put(3, 36, 25, -50);   /* over the NODATA cell (row 0, col 3): no surface */
    put(4, 80, 15, -50);   /* outside the grid: no surface */
    s.terrain = &terrain;
    assert_int_equal(ground_setup(&s), 0);
}

static void free_solver(void) {
    ground_free(&s);
    part_free(&s.ps);
}

static void test_counts(void **state) {
    (void)state;
    make_solver();
    s.t = 2;
    ground_check(&s);
    assert_int_equal(s.ground->max_below, 2);
    assert_int_equal(s.ground->snapshots, 1);
    assert_true(s.ground->first_t == 2);
    /* a later snapshot with one below: the maximum and the first time stay */
    s.ps.x[2][1] = 0;
    s.t = 3;
    ground_check(&s);
    assert_int_equal(s.ground->max_below, 2);
    assert_int_equal(s.ground->snapshots, 2);
    assert_true(s.ground->first_t == 2);
    /* a boundary particle below the terrain is not water: not counted */
    s.ps.kind[2] = PART_FLUID + 1;
    s.t = 4;
    ground_check(&s);
    assert_int_equal(s.ground->snapshots, 2);
    free_solver();
}

static void test_summary(void **state) {
    (void)state;
    make_solver();
    char buf[512] = "";
    FILE *f = fmemopen(buf, sizeof buf, "w");
    ground_summary(&s, f); /* nothing below yet */
    fclose(f);
    assert_non_null(strstr(buf, "below_terrain_max = 0\n"));
    assert_non_null(strstr(buf, "below_terrain_first_t = -1\n"));
    s.t = 7.5;
    ground_check(&s);
    memset(buf, 0, sizeof buf);
    f = fmemopen(buf, sizeof buf, "w");
    ground_summary(&s, f);
    fclose(f);
    assert_non_null(strstr(buf, "below_terrain_max = 2\n"));
    assert_non_null(strstr(buf, "below_terrain_snapshots = 1\n"));
    assert_non_null(strstr(buf, "below_terrain_first_t = 7.5\n"));
    free_solver();
}

/* a case without a terrain has no ground check, and a missing scene is an error of the
 * terrain's reader (scene_read_terrain, as the solver reads it) */
static void test_setup(void **state) {
    (void)state;
    memset(&s, 0, sizeof s);
    case_defaults(&s.cs);
    assert_int_equal(ground_setup(&s), 0);
    assert_null(s.ground);
    ground_check(&s); /* a no-op */
    char missing[160];
    path_in(missing, sizeof missing, "none.h5");
    ter_grid t;
    assert_int_equal(scene_read_terrain(missing, &t), -1);
    ground_free(&s);
    assert_null(s.ground);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_counts),
        cmocka_unit_test(test_summary),
        cmocka_unit_test(test_setup),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
