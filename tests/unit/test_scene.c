/* Unit tests for common/scene.c: layer allocation, a write/read round trip of every dataset and
 * body, the kind check, layer validation on reading, and the atomic write (a failed write leaves
 * the old file byte-identical). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "log.h"
#include "scene.h"
#include "test_util.h"

static int group_setup(void **state) {
    (void)state;
    if (tmpdir_make("scene")) return -1;
    log_init("test");
    return 0;
}

/* A 5 x 4 scene with two bodies, a dam and a NaN terrain cell. */
static void make_scene(scene_t *s) {
    memset(s, 0, sizeof *s);
    const double gt[6] = {500000, 10, 0, 5000000, 0, -10};
    assert_int_equal(ter_alloc(&s->t, 5, 4, gt), 0);
    s->t.crs_wkt = strdup("PROJCS[\"test\"]");
    s->t.source_crs_wkt = strdup("GEOGCS[\"src\"]");
    s->t.origin[0] = 500000;
    s->t.origin[1] = 4999960;
    s->t.origin[2] = 0;
    s->t.nodata_left = 1;
    for (size_t i = 0; i < 20; i++) s->t.z[i] = 100 + (double)i;
    s->t.z[7] = NAN;
    assert_int_equal(scene_alloc_layers(s), 0);
    for (size_t i = 0; i < 20; i++) {
        assert_true(isnan(s->level[i]));
        assert_int_equal(s->body[i], -1);
        assert_int_equal(s->dam[i], 0);
    }
    s->nbodies = 2;
    s->bodies = calloc(2, sizeof *s->bodies);
    s->bodies[0] = (scene_body){"lake/0", 105, 300, 200, 2};
    s->bodies[1] = (scene_body){"pond/north", 120, 10, 100, 1};
    s->body[0] = s->body[1] = 0;
    s->level[0] = s->level[1] = 105;
    s->body[15] = 1;
    s->level[15] = 120;
    s->dam[2] = s->dam[3] = 1;
}

static void test_round_trip(void **state) {
    (void)state;
    char p[200];
    path_in(p, sizeof p, "s.h5");
    scene_t s, r;
    make_scene(&s);
    assert_int_equal(scene_write_file(p, &s, "terrain sha=0123456789abcdef\n"), 0);
    assert_int_equal(scene_read_file(p, &r), 0);
    assert_int_equal(r.t.nx, 5);
    assert_int_equal(r.t.ny, 4);
    for (int k = 0; k < 6; k++) assert_true(r.t.gt[k] == s.t.gt[k]);
    for (int k = 0; k < 3; k++) assert_true(r.t.origin[k] == s.t.origin[k]);
    assert_string_equal(r.t.crs_wkt, s.t.crs_wkt);
    assert_string_equal(r.t.source_crs_wkt, s.t.source_crs_wkt);
    for (size_t i = 0; i < 20; i++) {
        if (i == 7) assert_true(isnan(r.t.z[i]));
        else assert_true(r.t.z[i] == s.t.z[i]);
        assert_true(isnan(s.level[i]) ? isnan(r.level[i]) : r.level[i] == s.level[i]);
        assert_int_equal(r.body[i], s.body[i]);
        assert_int_equal(r.dam[i], s.dam[i]);
    }
    assert_int_equal(r.nbodies, 2);
    for (size_t b = 0; b < 2; b++) {
        assert_string_equal(r.bodies[b].name, s.bodies[b].name);
        assert_true(r.bodies[b].level == s.bodies[b].level);
        assert_true(r.bodies[b].volume == s.bodies[b].volume);
        assert_true(r.bodies[b].area == s.bodies[b].area);
        assert_int_equal(r.bodies[b].cells, s.bodies[b].cells);
    }
    assert_null(r.t.manning);
    scene_free(&r);
    /* the terrain's Manning map goes into the scene file and back with its /terrain group */
    assert_int_equal(ter_alloc_manning(&s.t), 0);
    s.t.manning[4] = 0.033;
    assert_int_equal(scene_write_file(p, &s, NULL), 0);
    assert_int_equal(scene_read_file(p, &r), 0);
    assert_non_null(r.t.manning);
    assert_true(r.t.manning[4] == 0.033 && isnan(r.t.manning[5]));
    scene_free(&r);
    scene_free(&s);
}

static void test_no_bodies(void **state) {
    (void)state;
    char p[200];
    path_in(p, sizeof p, "s.h5");
    scene_t s, r;
    make_scene(&s);
    for (size_t i = 0; i < 20; i++) s.body[i] = -1;
    s.nbodies = 0;
    assert_int_equal(scene_write_file(p, &s, NULL), 0);
    assert_int_equal(scene_read_file(p, &r), 0);
    assert_int_equal(r.nbodies, 0);
    assert_int_equal(r.dam[3], 1);
    scene_free(&r);
    scene_free(&s);
}

/* A terrain file is not a scene; a body index past the table is rejected. */
static void test_read_errors(void **state) {
    (void)state;
    char p[200], q[200];
    path_in(p, sizeof p, "t.h5");
    path_in(q, sizeof q, "bad.h5");
    scene_t s, r;
    make_scene(&s);
    assert_int_equal(ter_write_file(p, &s.t, NULL), 0);
    assert_int_equal(scene_read_file(p, &r), -1);
    assert_null(r.level);
    s.body[4] = 5;
    assert_int_equal(scene_write_file(q, &s, NULL), 0);
    assert_int_equal(scene_read_file(q, &r), -1);
    assert_null(r.body);
    scene_free(&s);
}

static int same_file(const char *a, const char *b) {
    FILE *f = fopen(a, "rb"), *g = fopen(b, "rb");
    int same = f && g;
    while (same) {
        int x = fgetc(f), y = fgetc(g);
        if (x != y) same = 0;
        if (x == EOF || y == EOF) break;
    }
    if (f) fclose(f);
    if (g) fclose(g);
    return same;
}

/* A write that fails half way (a terrain without elevations) keeps the old file and leaves no
 * tmp file. */
static void test_atomic(void **state) {
    (void)state;
    char p[200], ref[200], cmd[600];
    path_in(p, sizeof p, "s.h5");
    path_in(ref, sizeof ref, "s.ref");
    scene_t s;
    make_scene(&s);
    assert_int_equal(scene_write_file(p, &s, NULL), 0);
    snprintf(cmd, sizeof cmd, "cp '%s' '%s'", p, ref);
    assert_int_equal(system(cmd), 0);
    double *z = s.t.z;
    s.t.z = NULL;
    assert_int_equal(scene_write_file(p, &s, NULL), -1);
    s.t.z = z;
    assert_true(same_file(p, ref));
    char tmp[220];
    snprintf(tmp, sizeof tmp, "%s.tmp", p);
    assert_int_not_equal(access(tmp, F_OK), 0);
    scene_free(&s);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_trip),
        cmocka_unit_test(test_no_bodies),
        cmocka_unit_test(test_read_errors),
        cmocka_unit_test(test_atomic),
    };
    return cmocka_run_group_tests(tests, group_setup, tmpdir_teardown);
}
