/* Unit tests for common/terrain.c (grid, cell lookup, terrain.h5 round trip with and without the
 * Manning map, deep copy, the SA surface) and
 * common/vector.c (GeoJSON features, CRS transform, footprints, attributes, distances). */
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
#include "terrain.h"
#include "vector.h"
#include "test_util.h"

static int group_setup(void **state) {
    (void)state;
    log_init("test");
    log_set_quiet(1);
    return tmpdir_make("terrain");
}

/* a 5 x 4 grid of 10 m cells, lower-left corner (500000, 5000000) */
static void make_grid(ter_grid *g) {
    const double gt[6] = {500000, 10, 0, 5000040, 0, -10};
    assert_int_equal(ter_alloc(g, 5, 4, gt), 0);
}

static void test_alloc_cells(void **state) {
    (void)state;
    ter_grid g;
    make_grid(&g);
    assert_true(isnan(g.z[0]) && isnan(g.z[19]));
    assert_null(g.crs_wkt);
    double X, Y;
    ter_cell_centre(&g, 0, 0, &X, &Y);
    assert_true(X == 500005 && Y == 5000035);
    size_t r, c;
    assert_int_equal(ter_cell_of(&g, 500049.9, 5000000.1, &r, &c), 0);
    assert_true(r == 3 && c == 4);
    assert_int_equal(ter_cell_of(&g, 500000, 5000040, &r, &c), 0);
    assert_true(r == 0 && c == 0);
    assert_int_equal(ter_cell_of(&g, 500050, 5000020, &r, &c), -1);
    assert_int_equal(ter_cell_of(&g, 500020, 5000040.5, &r, &c), -1);
    assert_int_equal(ter_cell_of(&g, 499999.9, 5000020, &r, &c), -1);
    assert_true(ter_cell_area(&g) == 100);
    ter_free(&g);
    assert_int_equal(ter_alloc(&g, 0, 4, (double[6]){0, 1, 0, 0, 0, -1}), -1);
}

static void test_round_trip(void **state) {
    (void)state;
    ter_grid g, h;
    make_grid(&g);
    for (size_t i = 0; i < 20; i++) g.z[i] = 100.0 + 0.1 * (double)i;
    g.z[7] = NAN;
    g.crs_wkt = strdup("PROJCS[\"WGS 84 / UTM zone 32N\"]");
    g.source_crs_wkt = strdup("GEOGCS[\"WGS 84\"]");
    g.origin[0] = 500000;
    g.origin[1] = 5000000;
    g.nodata_filled = 3;
    g.nodata_left = 1;
    char path[128];
    snprintf(path, sizeof path, "%s/terrain.h5", tmpdir);
    assert_int_equal(ter_write_file(path, &g, "dem sha=0123\n"), 0);
    assert_int_equal(ter_read_file(path, &h), 0);
    assert_int_equal(h.nx, 5);
    assert_int_equal(h.ny, 4);
    assert_memory_equal(h.gt, g.gt, sizeof g.gt);
    for (size_t i = 0; i < 20; i++)
        if (i == 7) assert_true(isnan(h.z[i]));
        else assert_true(h.z[i] == g.z[i]);
    assert_string_equal(h.crs_wkt, g.crs_wkt);
    assert_string_equal(h.source_crs_wkt, g.source_crs_wkt);
    assert_memory_equal(h.origin, g.origin, sizeof g.origin);
    assert_int_equal(h.nodata_filled, 3);
    assert_int_equal(h.nodata_left, 1);
    assert_null(h.manning); /* no map written, none read */
    ter_free(&h);

    /* the Manning map goes with the grid, NaN cells included */
    assert_int_equal(ter_alloc_manning(&g), 0);
    assert_true(isnan(g.manning[0]) && isnan(g.manning[19]));
    for (size_t i = 0; i < 20; i++) g.manning[i] = i == 3 ? NAN : 0.01 + 0.001 * (double)i;
    assert_int_equal(ter_write_file(path, &g, "dem sha=0123\n"), 0);
    assert_int_equal(ter_read_file(path, &h), 0);
    assert_non_null(h.manning);
    for (size_t i = 0; i < 20; i++)
        if (i == 3) assert_true(isnan(h.manning[i]));
        else assert_true(h.manning[i] == g.manning[i]);
    ter_free(&h);
    ter_free(&g);
    /* a file of another kind is refused */
    assert_int_equal(ter_read_file("/nonexistent/terrain.h5", &h), -1);
}

static void test_copy(void **state) {
    (void)state;
    ter_grid g, d;
    make_grid(&g);
    for (size_t i = 0; i < 20; i++) g.z[i] = (double)i;
    g.crs_wkt = strdup("PROJCS[\"x\"]");
    g.origin[2] = 7;
    g.nodata_left = 2;
    assert_int_equal(ter_copy(&g, &d), 0);
    assert_null(d.manning);
    assert_string_equal(d.source_crs_wkt, ""); /* NULL becomes "" */
    ter_free(&d);
    assert_int_equal(ter_alloc_manning(&g), 0);
    g.manning[5] = 0.033;
    assert_int_equal(ter_copy(&g, &d), 0);
    /* every array its own: both free cleanly, the copy keeps the values */
    assert_true(d.manning != g.manning && d.z != g.z && d.crs_wkt != g.crs_wkt);
    assert_true(d.manning[5] == 0.033 && isnan(d.manning[4]) && d.z[19] == 19);
    assert_string_equal(d.crs_wkt, g.crs_wkt);
    assert_true(d.origin[2] == 7 && d.nodata_left == 2);
    ter_free(&g);
    assert_true(d.manning[5] == 0.033);
    ter_free(&d);
}

static char *utm32_wkt(void) {
    /* the WKT of EPSG:32632 (vector.h takes WKT) */
    FILE *p = popen("gdalsrsinfo -o wkt1 EPSG:32632 2>/dev/null", "r");
    if (!p) return NULL;
    char *buf = calloc(1, 8192);
    size_t n = fread(buf, 1, 8191, p);
    pclose(p);
    if (n == 0) {
        free(buf);
        return NULL;
    }
    return buf;
}

/* a UTM 32N polygon with a hole, a line and a point, with attributes */
static const char *FEATURES =
    "{\"type\":\"FeatureCollection\",\n"
    "\"crs\":{\"type\":\"name\",\"properties\":{\"name\":\"urn:ogc:def:crs:EPSG::32632\"}},\n"
    "\"features\":[\n"
    "{\"type\":\"Feature\",\"properties\":{\"name\":\"lake\",\"level\":12.5,\"txt\":\"7.25\","
    "\"bad\":\"abc\"},\"geometry\":{\"type\":\"Polygon\",\"coordinates\":[\n"
    "[[500000,5000000],[500050,5000000],[500050,5000040],[500000,5000040],[500000,5000000]],\n"
    "[[500020,5000010],[500030,5000010],[500030,5000020],[500020,5000020],[500020,5000010]]]}},\n"
    "{\"type\":\"Feature\",\"properties\":{\"id\":\"dam1\"},\"geometry\":{\"type\":\"LineString\","
    "\"coordinates\":[[500000,5000025],[500050,5000025]]}},\n"
    "{\"type\":\"Feature\",\"properties\":{},\"geometry\":{\"type\":\"Point\","
    "\"coordinates\":[500012,5000033]}}\n"
    "]}\n";

static void test_vector_read(void **state) {
    (void)state;
    char *wkt = utm32_wkt();
    assert_non_null(wkt);
    char path[128];
    snprintf(path, sizeof path, "%s/f.geojson", tmpdir);
    write_text(path, FEATURES);
    vec_layer L;
    assert_int_equal(vec_read(path, wkt, &L), 0);
    assert_int_equal(L.n, 3);
    assert_int_equal(L.f[0].type, VEC_POLYGON);
    assert_int_equal(L.f[1].type, VEC_LINE);
    assert_int_equal(L.f[2].type, VEC_POINT);
    char buf[64];
    vec_label(&L, 0, buf, sizeof buf);
    assert_string_equal(buf, "'lake'");
    vec_label(&L, 1, buf, sizeof buf);
    assert_string_equal(buf, "'dam1'");
    vec_label(&L, 2, buf, sizeof buf);
    assert_true(buf[0] == '#');
    double v = 0;
    assert_int_equal(vec_attr_f64(&L, 0, "level", &v), 1);
    assert_true(v == 12.5);
    assert_int_equal(vec_attr_f64(&L, 0, "txt", &v), 1);
    assert_true(v == 7.25);
    assert_int_equal(vec_attr_f64(&L, 0, "bad", &v), -1);
    assert_int_equal(vec_attr_f64(&L, 0, "nosuch", &v), 0);
    assert_int_equal(vec_attr_str(&L, 0, "name", buf, sizeof buf), 1);
    assert_string_equal(buf, "lake");

    ter_grid g;
    make_grid(&g);
    uint8_t mask[20] = {0};
    /* polygon: every cell but the hole's one cell (row 2, column 2) */
    assert_int_equal(vec_rasterize(&L, 0, 0, &g, mask, 1), 19);
    assert_int_equal(mask[2 * 5 + 2], 0);
    memset(mask, 0, sizeof mask);
    /* line along the centres of row 1 (Y = 5000025): width 21 marks rows 0 to 2 */
    assert_int_equal(vec_rasterize(&L, 1, 21, &g, mask, 2), 15);
    assert_int_equal(mask[3 * 5 + 0], 0);
    assert_int_equal(mask[0 * 5 + 0], 2);
    assert_int_equal(mask[2 * 5 + 4], 2);
    assert_int_equal(vec_rasterize(&L, 1, 0, &g, mask, 2), -1);
    memset(mask, 0, sizeof mask);
    assert_int_equal(vec_rasterize(&L, 2, 0, &g, mask, 3), 1);
    assert_int_equal(mask[0 * 5 + 1], 3);
    double env[4];
    vec_envelope(&L, 0, env);
    assert_true(env[0] == 500000 && env[1] == 500050 && env[2] == 5000000 && env[3] == 5000040);
    assert_true(vec_distance(&L, 0, 500010, 5000010) == 0);
    assert_true(fabs(vec_distance(&L, 0, 500025, 5000015) - 5) < 1e-9); /* in the hole */
    assert_true(fabs(vec_distance(&L, 0, 500060, 5000020) - 10) < 1e-9);
    assert_true(fabs(vec_distance(&L, 2, 500015, 5000037) - 5) < 1e-9);
    ter_free(&g);
    vec_free(&L);

    /* the same features reprojected to WGS 84 and read back in UTM land where they were */
    char geo[128], cmd[512];
    snprintf(geo, sizeof geo, "%s/f4326.geojson", tmpdir);
    snprintf(cmd, sizeof cmd, "ogr2ogr -f GeoJSON -t_srs EPSG:4326 %s %s 2>/dev/null", geo, path);
    assert_int_equal(system(cmd), 0);
    assert_int_equal(vec_read(geo, wkt, &L), 0);
    vec_envelope(&L, 0, env);
    assert_true(fabs(env[0] - 500000) < 0.01 && fabs(env[3] - 5000040) < 0.01);
    vec_free(&L);

    /* no "crs" member (GDAL says WGS 84) but metric coordinates: taken as target-CRS */
    char nocrs[128];
    snprintf(nocrs, sizeof nocrs, "%s/nocrs.geojson", tmpdir);
    char *text = strdup(FEATURES);
    char *crs = strstr(text, "\"crs\"");
    char *nl = strchr(crs, '\n');
    memmove(crs, nl + 1, strlen(nl + 1) + 1);
    write_text(nocrs, text);
    free(text);
    assert_int_equal(vec_read(nocrs, wkt, &L), 0);
    vec_envelope(&L, 0, env);
    assert_true(env[0] == 500000 && env[3] == 5000040);
    vec_free(&L);
    free(wkt);
}

static void test_vector_errors(void **state) {
    (void)state;
    vec_layer L;
    char path[128];
    assert_int_equal(vec_read("/nonexistent/x.geojson", NULL, &L), -1);
    snprintf(path, sizeof path, "%s/empty.geojson", tmpdir);
    write_text(path, "{\"type\":\"FeatureCollection\",\"features\":[]}\n");
    assert_int_equal(vec_read(path, NULL, &L), -1);
    snprintf(path, sizeof path, "%s/nogeom.geojson", tmpdir);
    write_text(path, "{\"type\":\"FeatureCollection\",\"features\":[{\"type\":\"Feature\","
                     "\"properties\":{\"name\":\"x\"},\"geometry\":null}]}\n");
    assert_int_equal(vec_read(path, NULL, &L), -1);
    assert_int_equal(L.n, 0);
}

/* The SA terrain surface: planes through the cell centres of each triangle, split along the
 * diagonal with the smaller height difference (a-c on a tie), NaN outside the centres' hull. */
static void test_surface_z(void **state) {
    (void)state;
    ter_grid g;
    memset(&g, 0, sizeof g);
    double gt[6] = {100, 2, 0, 206, 0, -2}; /* centres at X 101, 103; Y 205, 203 */
    assert_int_equal(ter_alloc(&g, 2, 2, gt), 0);
    /* a (r0 c0) = 0, b (r0 c1) = 4, c (r1 c1) = 1, d (r1 c0) = 8: |a - c| = 1 < |b - d| = 4 */
    g.z[0] = 0;
    g.z[1] = 4;
    g.z[3] = 1;
    g.z[2] = 8;
    assert_true(ter_split_ac(0, 4, 1, 8) && !ter_split_ac(0, 1, 8, 4) && ter_split_ac(0, 1, 0, 1));
    assert_true(fabs(ter_surface_z(&g, 101, 205) - 0) < 1e-12);
    assert_true(fabs(ter_surface_z(&g, 103, 203) - 1) < 1e-12);
    assert_true(fabs(ter_surface_z(&g, 102, 204) - 0.5) < 1e-12); /* on the a-c diagonal */
    /* triangle a b c (u >= v): u = 0.75, v = 0.25 -> 0 + 0.75 * 4 + 0.25 * (1 - 4) */
    assert_true(fabs(ter_surface_z(&g, 102.5, 204.5) - 2.25) < 1e-12);
    /* triangle a c d (v > u): u = 0.25, v = 0.75 -> 0 + 0.75 * 8 + 0.25 * (1 - 8) */
    assert_true(fabs(ter_surface_z(&g, 101.5, 203.5) - 4.25) < 1e-12);
    assert_true(isnan(ter_surface_z(&g, 100.5, 204)) && isnan(ter_surface_z(&g, 102, 206)));
    g.z[2] = NAN; /* a NaN corner: no surface over its triangle, the other stays */
    assert_true(isnan(ter_surface_z(&g, 101.5, 203.5)));
    assert_true(fabs(ter_surface_z(&g, 102.5, 204.5) - 2.25) < 1e-12);
    ter_free(&g);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_alloc_cells),
        cmocka_unit_test(test_round_trip),
        cmocka_unit_test(test_copy),
        cmocka_unit_test(test_vector_read),
        cmocka_unit_test(test_vector_errors),
        cmocka_unit_test(test_surface_z),
    };
    return cmocka_run_group_tests(tests, group_setup, tmpdir_teardown);
}
