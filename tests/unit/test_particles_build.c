/* Unit tests for the spate-particles generator (stages/particles/particles.c, compiled in here):
 * lattice counts and positions, hydrostatic state, mass, walls to faces, block placement checks
 * and the two-file write. */
#include "../../stages/particles/particles.c"

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "test_util.h"

static char casepath[128];
static case_t cs;
static part_set ps;
static boundary_set bs;

static int group_setup(void **state) {
    (void)state;
    if (tmpdir_make("pbuild")) return -1;
    path_in(casepath, sizeof casepath, "case.ini");
    log_init("test");
    return 0;
}

/* Loads text as the case and runs particles_build with stderr captured in errbuf. */
static int build_text(const char *text) {
    write_text(casepath, text);
    capture_begin();
    int rc = case_load(casepath, &cs);
    if (rc == 0) rc = particles_build(&cs, &ps, &bs);
    capture_end();
    return rc;
}

static void build_ok(const char *text) {
    if (build_text(text) != 0) fail_msg("build failed: %s", errbuf);
}

static void build_fails(const char *text, const char *what) {
    if (build_text(text) == 0) {
        part_free(&ps);
        boundary_free(&bs);
        fail_msg("expected an error '%s'", what);
    }
    if (!strstr(errbuf, what)) fail_msg("expected '%s' in: %s", what, errbuf);
    assert_int_equal(ps.n, 0);
    assert_int_equal(bs.nf, 0);
}

static void done(void) {
    part_free(&ps);
    boundary_free(&bs);
}

#define DAM2D \
    "[domain]\ndim = 2\ndx = 0.05\n[run]\nt_end = 1\n[fluid]\nc0 = 50\n" \
    "[wall:tank]\nbox = 0 0 15 3\n[block:column]\nbox = 0 0 1 2\n"

/* ---------------------------------------------------------------- lattice */

static void test_lattice_2d(void **state) {
    (void)state;
    build_ok(DAM2D);
    assert_int_equal(ps.dim, 2);
    assert_int_equal(ps.n, 20 * 40);
    assert_near(ps.dx, 0.05, 0);
    assert_near(ps.h, 1.3 * 0.05, 1e-15);
    /* x fastest: particle i = ix + 20 iy */
    assert_near(ps.x[0][0], 0.025, 1e-12);
    assert_near(ps.x[1][0], 0.025, 1e-12);
    assert_near(ps.x[0][19], 0.975, 1e-12);
    assert_near(ps.x[1][20], 0.075, 1e-12);
    assert_near(ps.x[0][799], 0.975, 1e-12);
    assert_near(ps.x[1][799], 1.975, 1e-12);
    for (size_t i = 0; i < ps.n; i++) {
        assert_int_equal(ps.id[i], (int32_t)i);
        assert_int_equal(ps.kind[i], PART_FLUID);
        assert_true(ps.x[0][i] > 0 && ps.x[0][i] < 1);
        assert_true(ps.x[1][i] > 0 && ps.x[1][i] < 2);
        assert_near(ps.v[0][i], 0, 0);
    }
    done();
}

static void test_lattice_3d(void **state) {
    (void)state;
    build_ok("[domain]\ndim = 3\ndx = 0.1\n[run]\nt_end = 1\n"
             "[wall:tank]\nbox = 0 0 0 1 1 1\n"
             "[block:w]\nbox = 0.2 0 0 0.7 0.4 0.3\nvelocity = 0.1 0.2 0.3\n");
    assert_int_equal(ps.dim, 3);
    assert_int_equal(ps.n, 5 * 4 * 3);
    assert_near(ps.x[0][0], 0.25, 1e-12);
    assert_near(ps.x[1][0], 0.05, 1e-12);
    assert_near(ps.x[2][0], 0.05, 1e-12);
    size_t last = ps.n - 1;
    assert_near(ps.x[0][last], 0.65, 1e-12);
    assert_near(ps.x[1][last], 0.35, 1e-12);
    assert_near(ps.x[2][last], 0.25, 1e-12);
    assert_near(ps.x[2][20], 0.15, 1e-12); /* second z layer starts at 5*4 */
    assert_near(ps.v[2][7], 0.3, 0);
    /* hydrostatic on z in 3D, level = block top 0.3 */
    double c0 = case_sound_speed(&cs);
    assert_near(c0, 10 * sqrt(2 * 9.81 * 0.3), 1e-12);
    assert_near(ps.p[0], 1000 * 9.81 * (0.3 - 0.05), 1e-9);
    assert_near(ps.mass[0], ps.rho[0] * 1e-3, 1e-15);
    done();
}

static void test_hydrostatic_2d(void **state) {
    (void)state;
    build_ok(DAM2D);
    double p0 = 1000 * 9.81 * (2 - 0.025);
    assert_near(ps.p[0], p0, 1e-9);
    assert_near(ps.rho[0], 1000 + p0 / (50.0 * 50.0), 1e-9);
    assert_near(ps.mass[0], ps.rho[0] * 0.05 * 0.05, 1e-12);
    /* top particle */
    assert_near(ps.p[799], 1000 * 9.81 * 0.025, 1e-9);
    done();

    /* tait EOS; level below the block top clamps p at 0 */
    build_ok("[domain]\ndim = 2\ndx = 0.05\n[run]\nt_end = 1\n[fluid]\nc0 = 50\neos = tait\n"
             "[wall:tank]\nbox = 0 0 15 3\n[block:column]\nbox = 0 0 1 2\nlevel = 1\n");
    double B = 50.0 * 50.0 * 1000 / 7;
    double p1 = 1000 * 9.81 * (1 - 0.025);
    assert_near(ps.p[0], p1, 1e-9);
    assert_near(ps.rho[0], 1000 * pow(1 + p1 / B, 1.0 / 7), 1e-9);
    assert_near(ps.p[799], 0, 0);
    assert_near(ps.rho[799], 1000, 0);
    assert_near(ps.mass[799], 1000 * 0.05 * 0.05, 1e-12);
    done();
}

static void test_overlap_and_rounding(void **state) {
    (void)state;
    /* the second block overlaps the first on x in [0.5, 1]: only x > 1 is kept */
    build_ok("[domain]\ndim = 2\ndx = 0.1\n[run]\nt_end = 1\n[wall:tank]\nbox = 0 0 4 2\n"
             "[block:a]\nbox = 0 0 1 1\n[block:b]\nbox = 0.5 0 2 1\n");
    assert_int_equal(ps.n, 100 + 10 * 10);
    for (size_t i = 100; i < ps.n; i++) assert_true(ps.x[0][i] > 1);
    assert_int_equal(ps.id[ps.n - 1], (int32_t)ps.n - 1);
    done();
    /* a block inside an earlier one has no particles */
    build_fails("[domain]\ndim = 2\ndx = 0.1\n[run]\nt_end = 1\n[wall:tank]\nbox = 0 0 4 2\n"
                "[block:a]\nbox = 0 0 1 1\n[block:b]\nbox = 0.2 0.2 0.8 0.8\n",
                "case.ini:10: [block:b] box: the block has no particles");
    /* thinner than dx/2 */
    build_fails("[domain]\ndim = 2\ndx = 0.1\n[run]\nt_end = 1\n[wall:tank]\nbox = 0 0 4 2\n"
                "[block:a]\nbox = 0 0 1 0.04\n",
                "[block:a] box: the block has no particles");
    /* 1.04 / 0.1 is not whole: warning, 10 layers */
    build_ok("[domain]\ndim = 2\ndx = 0.1\n[run]\nt_end = 1\n[wall:tank]\nbox = 0 0 4 2\n"
             "[block:a]\nbox = 0 0 1.04 1\n");
    assert_int_equal(ps.n, 100);
    assert_non_null(strstr(errbuf, "warning"));
    assert_non_null(strstr(errbuf, "not a whole number"));
    done();
}

/* ---------------------------------------------------------------- walls */

static void test_box_walls_open_top(void **state) {
    (void)state;
    build_ok(DAM2D);
    assert_int_equal(bs.dim, 2);
    assert_int_equal(bs.nf, 3);
    assert_int_equal(bs.nv, 4);
    /* no face lies on the top y = 3 */
    for (size_t f = 0; f < bs.nf; f++) {
        int32_t a = bs.face[4 * f], b = bs.face[4 * f + 1];
        assert_int_equal(bs.face[4 * f + 2], -1);
        assert_false(bs.vert[3 * a + 1] == 3 && bs.vert[3 * b + 1] == 3);
        assert_int_equal(bs.group[f], 0);
        assert_int_equal(bs.slip[f], 0);
    }
    done();

    build_ok("[domain]\ndim = 3\ndx = 0.1\n[run]\nt_end = 1\n"
             "[wall:tank]\nbox = 0 0 0 2 1 1\nslip = no\nvelocity = 0 0.5 0\n"
             "[block:w]\nbox = 0 0 0 0.5 1 0.5\n");
    assert_int_equal(bs.nf, 5);
    assert_int_equal(bs.nv, 8);
    for (size_t f = 0; f < bs.nf; f++) {
        int top = 1;
        for (int k = 0; k < 4; k++) {
            assert_true(bs.face[4 * f + k] >= 0);
            top &= bs.vert[3 * bs.face[4 * f + k] + 2] == 1;
        }
        assert_false(top);
        assert_int_equal(bs.slip[f], 1);
        assert_near(bs.vel[3 * f + 1], 0.5, 0);
    }
    done();

    /* open = none: all 4 sides; every side open is an error */
    build_ok("[domain]\ndim = 2\ndx = 0.1\n[run]\nt_end = 1\n[wall:tank]\nbox = 0 0 4 2\nopen = none\n"
             "[block:a]\nbox = 0 0 1 1\n");
    assert_int_equal(bs.nf, 4);
    done();
    build_fails("[domain]\ndim = 2\ndx = 0.1\n[run]\nt_end = 1\n[wall:tank]\nbox = 0 0 4 2\n"
                "open = xmin xmax ymin ymax\n[block:a]\nbox = 0 0 1 1\n",
                "case.ini:6: [wall:tank] open: every side of the box is open");
}

static void test_polyline_and_faces(void **state) {
    (void)state;
    build_ok("[domain]\ndim = 2\ndx = 0.1\n[run]\nt_end = 1\n"
             "[wall:tank]\npolyline = 0 2 0 0 15 0 15 2\n[wall:ring]\npolyline = 5 0.5 6 0.5 6 1 5 0.5\n"
             "[block:a]\nbox = 0 0 1 1\n");
    assert_int_equal(bs.nf, 3 + 3);
    assert_int_equal(bs.nv, 4 + 3); /* the closed ring reuses its first vertex */
    assert_int_equal(bs.group[0], 0);
    assert_int_equal(bs.group[5], 1);
    assert_int_equal(bs.face[4 * 5 + 1], bs.face[4 * 3]);
    done();
    build_fails("[domain]\ndim = 2\ndx = 0.1\n[run]\nt_end = 1\n"
                "[wall:tank]\npolyline = 0 2 0 0 0 0 15 0\n[block:a]\nbox = 0 0 1 1\n",
                "case.ini:6: [wall:tank] polyline: zero-length segment");

    const char *head3 = "[domain]\ndim = 3\ndx = 0.1\n[run]\nt_end = 1\n"
                        "[wall:tank]\nbox = 0 0 0 2 1 1\n[block:w]\nbox = 0 0 0 0.5 1 0.5\n";
    char text[1024];
    snprintf(text, sizeof text, "%s[wall:lid]\nface = 0 0 1  2 0 1  2 1 1  0 1 1\n"
             "[wall:tri]\nface = 1 0 0  2 0 0  2 1 0.5\n", head3);
    build_ok(text);
    assert_int_equal(bs.nf, 5 + 2);
    assert_int_equal(bs.face[4 * 5 + 3] >= 0, 1);
    assert_int_equal(bs.face[4 * 6 + 3], -1);
    assert_int_equal(bs.group[6], 2);
    done();
    snprintf(text, sizeof text, "%s[wall:lid]\nface = 0 0 1  2 0 1  2 1 1  0 1 1.01\n", head3);
    build_fails(text, "case.ini:10: [wall:lid] face: the 4th vertex");
    snprintf(text, sizeof text, "%s[wall:lid]\nface = 0 0 1  2 0 1  0 1 1  2 1 1\n", head3);
    build_fails(text, "[wall:lid] face: the quad is not convex");
    snprintf(text, sizeof text, "%s[wall:lid]\nface = 0 0 1  1 0 1  2 0 1\n", head3);
    build_fails(text, "[wall:lid] face: the first three vertices are collinear");
}

/* ---------------------------------------------------------------- placement */

static void test_block_outside_tank(void **state) {
    (void)state;
    build_fails("[domain]\ndim = 2\ndx = 0.05\n[run]\nt_end = 1\n[wall:tank]\nbox = 0 0 15 3\n"
                "[block:column]\nbox = 14.5 0 16 1\n",
                "case.ini:8: [block:column] box: water block outside the tank: x from 14.5 to 16");
    build_fails("[domain]\ndim = 3\ndx = 0.1\n[run]\nt_end = 1\n[wall:tank]\nbox = 0 0 0 1 1 1\n"
                "[block:w]\nbox = 0 0 -0.5 0.5 0.5 0.5\n",
                "[block:w] box: water block outside the tank: z from -0.5 to 0.5");
    /* within 1e-9 m is inside */
    build_ok("[domain]\ndim = 2\ndx = 0.05\n[run]\nt_end = 1\n[wall:tank]\nbox = 0 0 15 3\n"
             "[block:column]\nbox = -1e-10 0 1 2\n");
    done();
    /* a periodic axis is not bounded by the walls, but by its range */
    build_ok("[domain]\ndim = 2\ndx = 0.1\nperiodic_x = 0 2\n[run]\nt_end = 1\n"
             "[wall:bot]\npolyline = 0 0 2 0\n[wall:top]\npolyline = 0 1 2 1\n"
             "[block:w]\nbox = 0 0 2 1\nvelocity = 1 0\n");
    assert_int_equal(ps.n, 200);
    done();
    build_fails("[domain]\ndim = 2\ndx = 0.1\nperiodic_x = 0 2\n[run]\nt_end = 1\n"
                "[wall:bot]\npolyline = 0 0 2 0\n[wall:top]\npolyline = 0 1 2 1\n"
                "[block:w]\nbox = 0 0 3 1\n",
                "water block outside the tank: x from 0 to 3 m, but periodic_x spans 0 to 2");
    /* domain box */
    build_fails("[domain]\ndim = 2\ndx = 0.1\nbox = 0 0 1 1\n[run]\nt_end = 1\n[block:w]\nbox = 0 0 2 1\n",
                "but the [domain] box spans 0 to 1");
}

static void test_wall_through_block(void **state) {
    (void)state;
    /* 2D: a baffle through the column */
    build_fails(DAM2D "[wall:baffle]\npolyline = 0.5 0.5 0.5 4\n",
                "case.ini:10: [block:column] box: water block outside the tank: wall [wall:baffle] "
                "(line 12) cuts through it");
    /* a wall along the block's edge does not cut it */
    build_ok(DAM2D "[wall:gate]\npolyline = 1 0 1 2\n");
    done();
    /* 3D: a tilted triangle through the block, and a quad just touching its top */
    const char *head3 = "[domain]\ndim = 3\ndx = 0.1\n[run]\nt_end = 1\n"
                        "[wall:tank]\nbox = 0 0 0 2 1 1\n[block:w]\nbox = 0 0 0 0.5 1 0.5\n";
    char text[1024];
    snprintf(text, sizeof text, "%s[wall:slope]\nface = 0 0 0.2  1 0 0.6  1 1 0.6\n", head3);
    build_fails(text, "[block:w] box: water block outside the tank: wall [wall:slope] (line 10) "
                      "cuts through it");
    snprintf(text, sizeof text, "%s[wall:lid]\nface = 0 0 0.5  0.5 0 0.5  0.5 1 0.5  0 1 0.5\n",
             head3);
    build_ok(text);
    done();
    /* a quad whose second triangle only crosses the block */
    snprintf(text, sizeof text,
             "%s[wall:q]\nface = 1 0 0.25  2 0 0.25  2 0.5 0.25  0.25 0.5 0.25\n", head3);
    build_fails(text, "wall [wall:q]");
}

static void test_no_walls(void **state) {
    (void)state;
    build_fails("[domain]\ndim = 2\ndx = 0.1\n[run]\nt_end = 1\n[block:w]\nbox = 0 0 1 1\n",
                "no [wall:NAME] section");
    build_ok("[domain]\ndim = 2\ndx = 0.1\nperiodic_x = 0 1\nperiodic_y = 0 1\n[run]\nt_end = 1\n"
             "[fluid]\nc0 = 10\n[block:w]\nbox = 0 0 1 1\n");
    assert_int_equal(ps.n, 100);
    assert_int_equal(bs.nf, 0);
    done();
    build_fails("[domain]\ndim = 2\ndx = 0.1\n[run]\nt_end = 1\n[wall:t]\nbox = 0 0 1 1\n",
                "no [block:NAME] section");
    build_fails("[domain]\ndim = 2\ndx = 0.1\nbox = 0 0 1 1\n[run]\nt_end = 1\n[fluid]\ngravity = 0 0\n"
                "[block:w]\nbox = 0 0 1 1\n",
                "[fluid] c0: cannot be 'auto' without gravity or flow");
}

/* ---------------------------------------------------------------- writing */

static long file_size(const char *p) {
    struct stat st;
    return stat(p, &st) == 0 ? (long)st.st_size : -1;
}

static void test_write_both(void **state) {
    (void)state;
    char pp[200], bp[200];
    path_in(pp, sizeof pp, "p.h5");
    path_in(bp, sizeof bp, "b.h5");
    build_ok(DAM2D);
    assert_int_equal(particles_write(&cs, &ps, &bs, pp, bp), 0);
    part_set r;
    assert_int_equal(part_read_file(pp, &r), 0);
    assert_int_equal(r.n, 800);
    assert_near(r.x[1][799], 1.975, 1e-12);
    assert_near(r.p[0], ps.p[0], 0);
    part_free(&r);
    boundary_set rb;
    assert_int_equal(boundary_read_file(bp, &rb), 0);
    assert_int_equal(rb.nf, 3);
    boundary_free(&rb);
    char tmp[220];
    snprintf(tmp, sizeof tmp, "%s.new.tmp", bp);
    assert_int_equal(access(tmp, F_OK), -1);

    /* a boundary path that cannot be written: the particle file is left as it was */
    long before = file_size(pp);
    ps.n = 10;
    assert_int_equal(particles_write(&cs, &ps, &bs, pp, "/nonexistent/dir/b.h5"), -1);
    assert_int_equal(file_size(pp), before);
    assert_int_equal(part_read_file(pp, &r), 0);
    assert_int_equal(r.n, 800);
    part_free(&r);
    snprintf(tmp, sizeof tmp, "%s.tmp", pp);
    assert_int_equal(access(tmp, F_OK), -1);
    ps.n = 800;
    assert_int_equal(particles_write(&cs, &ps, &bs, pp, pp), -1);
    done();
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lattice_2d),
        cmocka_unit_test(test_lattice_3d),
        cmocka_unit_test(test_hydrostatic_2d),
        cmocka_unit_test(test_overlap_and_rounding),
        cmocka_unit_test(test_box_walls_open_top),
        cmocka_unit_test(test_polyline_and_faces),
        cmocka_unit_test(test_block_outside_tank),
        cmocka_unit_test(test_wall_through_block),
        cmocka_unit_test(test_no_walls),
        cmocka_unit_test(test_write_both),
    };
    return cmocka_run_group_tests(tests, group_setup, tmpdir_teardown);
}
