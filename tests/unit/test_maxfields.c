/* Unit tests for spate-maxfields (stages/maxfields/maxfields.c and quicklook.c, compiled in
 * here): the FD2320 debris factor at its depth limits, the hazard rating d (v + 0.5) + DF against
 * the textbook form, one cell over a series (and the bounds of the running maxima), the class
 * limits, the COG overview rule, --times parsing and the colour ramps' ends. The rasters
 * themselves are tested black-box in tests/stage/maxfields_*.sh. */
#include "../../stages/maxfields/maxfields.c"
#include "../../stages/maxfields/quicklook.c"

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

static void test_debris_factor(void **state) {
    (void)state;
    assert_true(mxf_debris_factor(0) == 0);
    assert_true(mxf_debris_factor(0.25) == 0);
    assert_true(mxf_debris_factor(0.2501) == 0.5);
    assert_true(mxf_debris_factor(0.75) == 0.5);
    assert_true(mxf_debris_factor(0.7501) == 1);
    assert_true(mxf_debris_factor(5) == 1);
}

static void test_hazard_rating(void **state) {
    (void)state;
    /* HR = d (v + 0.5) + DF with v = q / d */
    const double d[] = {0.1, 0.3, 0.6, 1.0, 2.5}, v[] = {0, 0.5, 1.2, 2.0, 3.0};
    for (size_t i = 0; i < 5; i++)
        for (size_t j = 0; j < 5; j++) {
            double want = d[i] * (v[j] + 0.5) + mxf_debris_factor(d[i]);
            assert_true(fabs(mxf_hazard_rating(d[i], d[i] * v[j]) - want) < 1e-12);
        }
    assert_true(mxf_hazard_rating(0, 0.3) == 0);
    assert_true(mxf_hazard_rating(NAN, 1) == 0);
    /* the worked cell of the stage test: d 0.6 m, |q| 1 m2/s */
    assert_true(fabs(mxf_hazard_rating(0.6, 1.0) - 1.8) < 1e-12);
}

static void test_hazard_cell(void **state) {
    (void)state;
    /* two cells interleaved (stride 2): cell 0 of the stage test's cell A, cell 1 zero */
    const float d[6] = {0.2f, 0, 0.6f, 0, 0.4f, 0}, qx[6] = {0.1f, 0, 0.6f, 0, 0.2f, 0},
                qy[6] = {0, 0, 0.8f, 0, 0, 0};
    int up = -1;
    assert_true(fabs(mxf_hazard_cell(d, qx, qy, 3, 2, 0.6, 1.0, &up) - 1.8) < 1e-6);
    assert_int_equal(up, 0);
    /* a peak between samples: the running maxima give the lower bounds */
    assert_true(fabs(mxf_hazard_cell(d, qx, qy, 3, 2, 2.0, 1.0, &up) - 2.0) < 1e-12);
    assert_int_equal(up, 1); /* 0.5 * 2 + DF 1 = 2 > 1.8 */
    assert_true(fabs(mxf_hazard_cell(d, qx, qy, 3, 2, 0.6, 2.5, &up) - 2.5) < 1e-12);
    assert_int_equal(up, 1); /* max_q 2.5 > 1.8 */
    assert_true(mxf_hazard_cell(d + 1, qx + 1, qy + 1, 3, 2, 0, 0, &up) == 0);
    assert_int_equal(up, 0);
    /* no series: the upper bound from the maxima */
    assert_true(fabs(mxf_hazard_cell(NULL, NULL, NULL, 0, 0, 0.6, 1.0, &up) - 1.8) < 1e-12);
    assert_true(fabs(mxf_hazard_cell(NULL, NULL, NULL, 0, 0, 1.0, 0.2, NULL) - 1.7) < 1e-12);
}

static void test_hazard_class(void **state) {
    (void)state;
    assert_int_equal(mxf_hazard_class(3, 0), MXF_HZ_NONE);
    assert_int_equal(mxf_hazard_class(0, 1), MXF_HZ_LOW);
    assert_int_equal(mxf_hazard_class(0.7499, 1), MXF_HZ_LOW);
    assert_int_equal(mxf_hazard_class(0.75, 1), MXF_HZ_MODERATE);
    assert_int_equal(mxf_hazard_class(1.25, 1), MXF_HZ_SIGNIFICANT);
    assert_int_equal(mxf_hazard_class(1.9999, 1), MXF_HZ_SIGNIFICANT);
    assert_int_equal(mxf_hazard_class(2.0, 1), MXF_HZ_EXTREME);
    assert_string_equal(mxf_hazard_names[MXF_HZ_EXTREME], "extreme (danger for all)");
}

static void test_overview_count(void **state) {
    (void)state;
    /* levels while the halved largest side (rounded up) stays >= MXF_OVERVIEW_MIN = 16 */
    assert_int_equal(MXF_OVERVIEW_MIN, 16);
    assert_int_equal(mxf_overview_count(6, 4), 0);      /* the stage test's grid */
    assert_int_equal(mxf_overview_count(30, 30), 0);    /* 15 */
    assert_int_equal(mxf_overview_count(31, 2), 1);     /* 16 */
    assert_int_equal(mxf_overview_count(2, 40), 1);     /* 20; 10 */
    assert_int_equal(mxf_overview_count(80, 40), 2);    /* the demo: 40, 20; 10 */
    assert_int_equal(mxf_overview_count(432, 230), 4);  /* Malpasset: 216, 108, 54, 27; 14 */
    assert_int_equal(mxf_overview_count(100000, 1), 12); /* 50000 ... 25 (2^12 = 4096) */
    assert_int_equal(mxf_overview_count(0, 0), 0);
}

static void test_parse_times(void **state) {
    (void)state;
    double *t;
    size_t n;
    char err[160];
    assert_int_equal(mxf_parse_times("600,1200.5,0", &t, &n, err, sizeof err), 0);
    assert_int_equal(n, 3);
    assert_true(t[0] == 600 && t[1] == 1200.5 && t[2] == 0);
    free(t);
    assert_int_equal(mxf_parse_times("10,x", &t, &n, err, sizeof err), -1);
    assert_non_null(strstr(err, "item 2 'x'"));
    assert_null(t);
    assert_int_equal(mxf_parse_times("", &t, &n, err, sizeof err), -1);
    assert_int_equal(mxf_parse_times("5,", &t, &n, err, sizeof err), -1);
    assert_int_equal(mxf_parse_times("-1", &t, &n, err, sizeof err), -1);
    assert_int_equal(mxf_parse_times("inf", &t, &n, err, sizeof err), -1);
    assert_true(mxf_time_unit("h") == 3600 && mxf_time_unit("min") == 60);
    assert_true(mxf_time_unit("s") == 1 && mxf_time_unit("days") == 0);
}

static void test_ramps(void **state) {
    (void)state;
    uint8_t a[3], b[3];
    mxf_ramp_rgb(MXF_RAMP_DEPTH, 0, a);
    assert_memory_equal(a, ql_stops[MXF_RAMP_DEPTH][0], 3);
    mxf_ramp_rgb(MXF_RAMP_DEPTH, 1, a);
    assert_memory_equal(a, ql_stops[MXF_RAMP_DEPTH][4], 3);
    mxf_ramp_rgb(MXF_RAMP_SPEED, -3, a); /* clamped */
    mxf_ramp_rgb(MXF_RAMP_SPEED, 0, b);
    assert_memory_equal(a, b, 3);
    mxf_ramp_rgb(MXF_RAMP_TIME, NAN, a);
    assert_memory_equal(a, ql_stops[MXF_RAMP_TIME][0], 3);
    /* every character the legends use has a glyph */
    const char *s = "Maximum depth speed Flood arrival time hazard (FD2320) m2/s min 0.75-1.25 HR >= < ?";
    for (const char *p = s; *p; p++) assert_non_null(ql_find(*p));
}

int main(void) {
    log_init("test");
    log_set_quiet(1);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_debris_factor),
        cmocka_unit_test(test_hazard_rating),
        cmocka_unit_test(test_hazard_cell),
        cmocka_unit_test(test_hazard_class),
        cmocka_unit_test(test_overview_count),
        cmocka_unit_test(test_parse_times),
        cmocka_unit_test(test_ramps),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
