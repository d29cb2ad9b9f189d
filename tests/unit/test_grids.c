/* Unit tests for common/grids.c: initial field values, the series append, the grids.h5 round
 * trip (fields, attributes, float32 series with one chunk per time slice, deflate), an empty
 * series, and the errors of wrong, missing or inconsistent files (an existing file is untouched
 * by a failed write). */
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

#include "grids.h"
#include "log.h"
#include "terrain.h"
#include "test_util.h"

static int group_setup(void **state) {
    (void)state;
    log_init("test");
    log_set_quiet(1);
    return tmpdir_make("grids");
}

/* 6 x 4 cells of 10 m, lower-left corner (500000, 5000000) */
static const double GT[6] = {500000, 10, 0, 5000040, 0, -10};
#define NX 6
#define NY 4
#define NC (NX * NY)

/* A filled set: every field i + 100 f, three times of the series with known values. */
static void make_set(grd_set *g) {
    assert_int_equal(grd_alloc(g, NX, NY, GT), 0);
    for (int f = 0; f < GRD_NFIELDS; f++)
        for (int i = 0; i < NC; i++) g->field[f][i] = i + 100.0 * f + 0.25;
    g->field[GRD_ARRIVAL][3] = NAN;
    g->crs_wkt = strdup("PROJCS[\"test\"]");
    g->origin[0] = 500000;
    g->origin[1] = 5000000;
    g->origin[2] = 12.5;
    g->threshold = 0.02;
    float d[NC], qx[NC], qy[NC];
    for (int k = 0; k < 3; k++) {
        for (int i = 0; i < NC; i++) {
            d[i] = 0.5f * k + 0.01f * i;
            qx[i] = -0.1f * k;
            qy[i] = 0.2f * k + i;
        }
        assert_int_equal(grd_append(g, 10.0 * (k + 1), d, qx, qy), 0);
    }
}

/* Runs grd_read_file with stderr captured in errbuf. */
static int read_capture(const char *path, grd_set *g) {
    capture_begin();
    int rc = grd_read_file(path, g);
    capture_end();
    return rc;
}

static void read_fails(const char *path, const char *want) {
    grd_set g;
    if (read_capture(path, &g) == 0) {
        grd_free(&g);
        fail_msg("expected an error '%s' reading %s", want, path);
    }
    if (!strstr(errbuf, want)) fail_msg("expected '%s' in: %s", want, errbuf);
    assert_null(g.field[0]);
    assert_null(g.depth);
}

static void test_alloc_values(void **state) {
    (void)state;
    grd_set g;
    assert_int_equal(grd_alloc(&g, NX, NY, GT), 0);
    assert_true(g.nx == NX && g.ny == NY && g.nt == 0);
    assert_null(g.depth);
    assert_null(g.crs_wkt);
    assert_true(g.gt[3] == 5000040 && g.gt[5] == -10);
    for (int i = 0; i < NC; i++) {
        assert_true(isnan(g.field[GRD_TERRAIN_Z][i]));
        assert_true(g.field[GRD_MAX_DEPTH][i] == 0 && g.field[GRD_MAX_Q][i] == 0);
        assert_true(g.field[GRD_MAX_SPEED][i] == 0 && g.field[GRD_MAX_LEVEL][i] == 0);
        assert_true(isnan(g.field[GRD_ARRIVAL][i]) && isnan(g.field[GRD_T_MAX_DEPTH][i]));
        assert_true(g.field[GRD_WET_DURATION][i] == 0);
    }
    assert_string_equal(grd_field_names[GRD_MAX_SPEED], "max_speed");
    assert_string_equal(grd_field_names[GRD_WET_DURATION], "wet_duration");
    grd_free(&g);
    assert_null(g.field[0]);
    grd_free(&g); /* twice is harmless */
    assert_int_equal(grd_alloc(&g, 0, 3, GT), -1);
}

static void test_append(void **state) {
    (void)state;
    grd_set g;
    make_set(&g);
    assert_int_equal(g.nt, 3);
    assert_true(g.time[0] == 10 && g.time[2] == 30);
    assert_true(g.depth[2 * NC + 5] == 0.5f * 2 + 0.01f * 5);
    assert_true(g.qy[1 * NC + 7] == 0.2f + 7);
    float z[NC] = {0};
    assert_int_equal(grd_append(&g, 30.0, z, z, z), -1); /* not after the last time */
    assert_int_equal(grd_append(&g, 40.0, z, NULL, z), -1);
    assert_int_equal(g.nt, 3);
    assert_int_equal(grd_append(&g, 40.0, z, z, z), 0);
    assert_true(g.nt == 4 && g.depth[3 * NC + 1] == 0 && g.depth[2 * NC + 1] == 1.01f);
    grd_free(&g);
}

static void test_round_trip(void **state) {
    (void)state;
    char p[200];
    path_in(p, sizeof p, "grids.h5");
    grd_set g, r;
    make_set(&g);
    assert_int_equal(grd_write_file(p, &g, "case.ini sha=0123\n"), 0);
    assert_int_equal(grd_read_file(p, &r), 0);
    assert_true(r.nx == NX && r.ny == NY && r.nt == 3);
    for (int k = 0; k < 6; k++) assert_true(r.gt[k] == GT[k]);
    assert_string_equal(r.crs_wkt, "PROJCS[\"test\"]");
    assert_true(r.origin[0] == 500000 && r.origin[1] == 5000000 && r.origin[2] == 12.5);
    assert_true(r.threshold == 0.02);
    for (int f = 0; f < GRD_NFIELDS; f++)
        for (int i = 0; i < NC; i++) {
            double a = g.field[f][i], b = r.field[f][i];
            assert_true((isnan(a) && isnan(b)) || a == b);
        }
    assert_true(isnan(r.field[GRD_ARRIVAL][3]));
    assert_memory_equal(r.time, g.time, 3 * sizeof(double));
    assert_memory_equal(r.depth, g.depth, 3 * NC * sizeof(float));
    assert_memory_equal(r.qx, g.qx, 3 * NC * sizeof(float));
    assert_memory_equal(r.qy, g.qy, 3 * NC * sizeof(float));
    assert_false(access(p, F_OK) != 0);
    char tmp[220];
    snprintf(tmp, sizeof tmp, "%s.tmp", p);
    assert_true(access(tmp, F_OK) != 0);

    /* storage: float32 little-endian, one chunk per time slice, deflate */
    hid_t f = h5f_open(p, "grids", GRD_SCHEMA_VERSION);
    assert_true(f >= 0);
    hid_t ds = H5Dopen2(f, "grids/series/depth", H5P_DEFAULT);
    assert_true(ds >= 0);
    hid_t type = H5Dget_type(ds), dcpl = H5Dget_create_plist(ds);
    assert_true(H5Tequal(type, H5T_IEEE_F32LE) > 0);
    hsize_t ch[3];
    assert_int_equal(H5Pget_chunk(dcpl, 3, ch), 3);
    assert_true(ch[0] == 1 && ch[1] == NY && ch[2] == NX);
    int deflate = 0;
    for (int k = 0; k < H5Pget_nfilters(dcpl); k++) {
        unsigned flags;
        size_t nel = 0;
        if (H5Pget_filter2(dcpl, (unsigned)k, &flags, &nel, NULL, 0, NULL, NULL) ==
            H5Z_FILTER_DEFLATE)
            deflate = 1;
    }
    assert_true(deflate);
    H5Pclose(dcpl);
    H5Tclose(type);
    H5Dclose(ds);
    char *inputs = NULL;
    assert_int_equal(h5f_attr_get_str(f, ".", "inputs", &inputs), 0);
    assert_string_equal(inputs, "case.ini sha=0123\n");
    free(inputs);
    h5f_close(f);
    grd_free(&g);
    grd_free(&r);
}

static void test_empty_series(void **state) {
    (void)state;
    char p[200];
    path_in(p, sizeof p, "grids_empty.h5");
    grd_set g, r;
    assert_int_equal(grd_alloc(&g, NX, NY, GT), 0);
    assert_int_equal(grd_write_file(p, &g, NULL), 0);
    assert_int_equal(grd_read_file(p, &r), 0);
    assert_true(r.nt == 0 && !r.time && !r.depth && !r.qx && !r.qy);
    assert_string_equal(r.crs_wkt, "");
    assert_true(isnan(r.field[GRD_TERRAIN_Z][0]) && r.field[GRD_MAX_DEPTH][0] == 0);
    assert_true(r.threshold == 0.05);
    grd_free(&g);
    grd_free(&r);
}

static void test_failed_write_keeps_file(void **state) {
    (void)state;
    char p[200];
    path_in(p, sizeof p, "grids_keep.h5");
    grd_set g, r;
    make_set(&g);
    assert_int_equal(grd_write_file(p, &g, NULL), 0);
    float *saved = g.qx;
    g.qx = NULL; /* a series without data */
    assert_int_equal(grd_write_file(p, &g, NULL), -1);
    g.qx = saved;
    assert_int_equal(grd_write_file("/nonexistent_dir_spate/grids.h5", &g, NULL), -1);
    assert_int_equal(grd_read_file(p, &r), 0);
    assert_int_equal(r.nt, 3);
    grd_free(&r);
    grd_free(&g);
}

static void test_read_errors(void **state) {
    (void)state;
    char p[200];
    path_in(p, sizeof p, "missing.h5");
    read_fails(p, "cannot open");

    /* a terrain file is not a grids file */
    ter_grid t;
    assert_int_equal(ter_alloc(&t, NX, NY, GT), 0);
    t.crs_wkt = strdup("PROJCS[\"test\"]");
    path_in(p, sizeof p, "terrain.h5");
    assert_int_equal(ter_write_file(p, &t, NULL), 0);
    ter_free(&t);
    read_fails(p, "expected a 'grids' file");

    /* a field of another size */
    path_in(p, sizeof p, "bad_size.h5");
    h5f_writer w;
    assert_int_equal(h5f_create(&w, p, "grids", GRD_SCHEMA_VERSION, NULL), 0);
    double z[NC + NY] = {0};
    for (int f = 0; f < GRD_NFIELDS; f++) {
        char path[64];
        snprintf(path, sizeof path, "grids/%s", grd_field_names[f]);
        assert_int_equal(h5f_write_f64_2d(w.file, path, z, NY, f == GRD_MAX_Q ? NX + 1 : NX), 0);
    }
    assert_int_equal(h5f_commit(&w), 0);
    read_fails(p, "/grids/max_q: 4 x 7 cells");

    /* a missing series */
    path_in(p, sizeof p, "no_series.h5");
    assert_int_equal(h5f_create(&w, p, "grids", GRD_SCHEMA_VERSION, NULL), 0);
    for (int f = 0; f < GRD_NFIELDS; f++) {
        char path[64];
        snprintf(path, sizeof path, "grids/%s", grd_field_names[f]);
        assert_int_equal(h5f_write_f64_2d(w.file, path, z, NY, NX), 0);
    }
    double th = 0.05;
    assert_int_equal(h5f_attr_set_f64(w.file, "grids", "geotransform", GT, 6), 0);
    assert_int_equal(h5f_attr_set_f64(w.file, "grids", "threshold", &th, 1), 0);
    double times[2] = {1, 2};
    assert_int_equal(h5f_write_f64(w.file, "grids/series/time", times, 2), 0);
    assert_int_equal(h5f_commit(&w), 0);
    read_fails(p, "/grids/series/depth: not found");
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_alloc_values),
        cmocka_unit_test(test_append),
        cmocka_unit_test(test_round_trip),
        cmocka_unit_test(test_empty_series),
        cmocka_unit_test(test_failed_write_keeps_file),
        cmocka_unit_test(test_read_errors),
    };
    return cmocka_run_group_tests(tests, group_setup, tmpdir_teardown);
}
