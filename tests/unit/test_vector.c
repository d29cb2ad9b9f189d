/* Unit tests for the footprints of common/vector.c (vec_rasterize): cells whose centre lies inside
 * a polygon against GEOS's point-in-polygon, polygons that share edges through cell centres,
 * overlapping MultiPolygon parts, and lines of a width against the exact distance. The reading
 * of features, attributes and distances is tested in test_terrain.c. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <ogr_api.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "log.h"
#include "terrain.h"
#include "vector.h"
#include "test_util.h"

/* the grid of every test: 12 x 10 cells of 1 m, north-west corner (0, 10) */
enum { NX = 12, NY = 10 };
static const double GT[6] = {0, 1, 0, 10, 0, -1};

static int group_setup(void **state) {
    (void)state;
    log_init("test");
    log_set_quiet(1);
    return tmpdir_make("vector");
}

/* Reads the GeoJSON geometries geoms[0..n) (no CRS: read as they are) as the features of L. */
static void read_geoms(const char *name, const char *const *geoms, int n, vec_layer *L) {
    char text[8192], path[200];
    size_t len = (size_t)snprintf(text, sizeof text, "{\"type\":\"FeatureCollection\",\"features\":[");
    for (int k = 0; k < n; k++)
        len += (size_t)snprintf(text + len, sizeof text - len,
                                "%s{\"type\":\"Feature\",\"properties\":{},\"geometry\":%s}",
                                k ? "," : "", geoms[k]);
    snprintf(text + len, sizeof text - len, "]}");
    path_in(path, sizeof path, name);
    write_text(path, text);
    assert_int_equal(vec_read(path, "", L), 0);
    assert_int_equal(L->n, (size_t)n);
}

static void make_grid(ter_grid *g) { assert_int_equal(ter_alloc(g, NX, NY, GT), 0); }

/* A polygon with unround vertices and a hole (no centre on an edge): the cells are those whose
 * centre GEOS finds inside (OGR_G_Contains). */
static void test_polygon_centres(void **state) {
    (void)state;
    const char *geo[] = {"{\"type\":\"Polygon\",\"coordinates\":[[[0.3,0.7],[11.1,2.2],[8.9,9.6],"
                         "[4.05,6.3],[1.2,9.1],[0.3,0.7]],[[3.3,2.1],[6.7,2.9],[5.2,5.3],[3.3,2.1]]]}"};
    vec_layer L;
    read_geoms("star.geojson", geo, 1, &L);
    ter_grid g;
    make_grid(&g);
    uint8_t mask[NX * NY] = {0};
    long n = vec_rasterize(&L, 0, 0, &g, mask, 7);
    OGRGeometryH poly = OGR_F_GetGeometryRef((OGRFeatureH)L.f[0].feat);
    long inside = 0;
    for (size_t r = 0; r < NY; r++)
        for (size_t c = 0; c < NX; c++) {
            double X, Y;
            ter_cell_centre(&g, r, c, &X, &Y);
            OGRGeometryH p = OGR_G_CreateGeometry(wkbPoint);
            OGR_G_SetPoint_2D(p, 0, X, Y);
            int in = OGR_G_Contains(poly, p);
            OGR_G_DestroyGeometry(p);
            inside += in;
            if (mask[r * NX + c] != (in ? 7 : 0))
                fail_msg("cell (%zu, %zu): marked %d, GEOS says %s", r, c, mask[r * NX + c],
                         in ? "inside" : "outside");
        }
    assert_true(inside > 20);
    assert_int_equal(n, inside);
    ter_free(&g);
    vec_free(&L);
}

/* Burns every feature of L into its own mask and counts how many features hold each cell. */
static void count_cover(const vec_layer *L, const ter_grid *g, int count[NX * NY]) {
    memset(count, 0, NX * NY * sizeof *count);
    for (size_t i = 0; i < L->n; i++) {
        uint8_t mask[NX * NY] = {0};
        assert_true(vec_rasterize(L, i, 0, g, mask, 1) > 0);
        for (int k = 0; k < NX * NY; k++) count[k] += mask[k];
    }
}

/* Four quadrants split through a column and a row of centres (x = 4.5, y = 5.5), and two
 * triangles split by a diagonal through centres: every cell in exactly one polygon; a centre on
 * the north-south split goes east, one on the east-west split north. */
static void test_shared_edges(void **state) {
    (void)state;
    const char *quad[] = {
        "{\"type\":\"Polygon\",\"coordinates\":[[[-1,-1],[4.5,-1],[4.5,5.5],[-1,5.5],[-1,-1]]]}",
        "{\"type\":\"Polygon\",\"coordinates\":[[[4.5,-1],[13,-1],[13,5.5],[4.5,5.5],[4.5,-1]]]}",
        "{\"type\":\"Polygon\",\"coordinates\":[[[-1,5.5],[4.5,5.5],[4.5,11],[-1,11],[-1,5.5]]]}",
        "{\"type\":\"Polygon\",\"coordinates\":[[[4.5,5.5],[13,5.5],[13,11],[4.5,11],[4.5,5.5]]]}"};
    vec_layer L;
    read_geoms("quad.geojson", quad, 4, &L);
    ter_grid g;
    make_grid(&g);
    int count[NX * NY];
    count_cover(&L, &g, count);
    for (int k = 0; k < NX * NY; k++)
        if (count[k] != 1) fail_msg("cell %d lies in %d quadrants", k, count[k]);
    uint8_t ne[NX * NY] = {0};
    /* the north-east quadrant: columns 4.. (centre 4.5 on its west edge), rows ..4 (centre 5.5) */
    assert_int_equal(vec_rasterize(&L, 3, 0, &g, ne, 1), (NX - 4) * 5);
    assert_int_equal(ne[4 * NX + 4], 1);
    assert_int_equal(ne[5 * NX + 4] + ne[4 * NX + 3], 0);
    vec_free(&L);
    const char *tri[] = {
        "{\"type\":\"Polygon\",\"coordinates\":[[[-0.5,-0.5],[12.5,-0.5],[12.5,12.5],[-0.5,-0.5]]]}",
        "{\"type\":\"Polygon\",\"coordinates\":[[[-0.5,-0.5],[12.5,12.5],[-0.5,12.5],[-0.5,-0.5]]]}"};
    read_geoms("tri.geojson", tri, 2, &L);
    count_cover(&L, &g, count);
    for (int k = 0; k < NX * NY; k++)
        if (count[k] != 1) fail_msg("cell %d lies in %d triangles", k, count[k]);
    ter_free(&g);
    vec_free(&L);
}

/* A MultiPolygon of two overlapping squares covers their union (not the even-odd set of all
 * four rings, which would leave the overlap out). */
static void test_multipolygon_overlap(void **state) {
    (void)state;
    const char *geo[] = {"{\"type\":\"MultiPolygon\",\"coordinates\":["
                         "[[[1,1],[6,1],[6,6],[1,6],[1,1]]],[[[3,3],[9,3],[9,8],[3,8],[3,3]]]]}"};
    vec_layer L;
    read_geoms("multi.geojson", geo, 1, &L);
    ter_grid g;
    make_grid(&g);
    uint8_t mask[NX * NY] = {0};
    assert_int_equal(vec_rasterize(&L, 0, 0, &g, mask, 1), 25 + 30 - 9);
    assert_int_equal(mask[(NY - 1 - 4) * NX + 4], 1); /* centre (4.5, 4.5): in both squares */
    ter_free(&g);
    vec_free(&L);
}

/* Lines of a width: a band 2 m wide along a row of centres covers 2 rows (the south one, whose
 * centres lie on its edge), along a column 2 columns (the west one); a slanted line with round
 * ends covers the cells within width/2 of it, except centres within 1e-3 m of that distance. */
static void test_line_band(void **state) {
    (void)state;
    const char *geo[] = {"{\"type\":\"LineString\",\"coordinates\":[[-5,4.5],[20,4.5]]}",
                         "{\"type\":\"LineString\",\"coordinates\":[[6.5,-5],[6.5,20]]}",
                         "{\"type\":\"LineString\",\"coordinates\":[[1.3,1.1],[7.7,5.9],[10.2,2.4]]}"};
    vec_layer L;
    read_geoms("lines.geojson", geo, 3, &L);
    ter_grid g;
    make_grid(&g);
    uint8_t mask[NX * NY] = {0};
    assert_int_equal(vec_rasterize(&L, 0, 2, &g, mask, 1), 2 * NX);
    assert_true(mask[(NY - 1 - 4) * NX] && mask[(NY - 1 - 3) * NX] && !mask[(NY - 1 - 5) * NX]);
    memset(mask, 0, sizeof mask);
    assert_int_equal(vec_rasterize(&L, 1, 2, &g, mask, 1), 2 * NY);
    assert_true(mask[5] && mask[6] && !mask[7]);
    memset(mask, 0, sizeof mask);
    double h = 1.7;
    long n = vec_rasterize(&L, 2, 2 * h, &g, mask, 1), near = 0;
    OGRGeometryH line = OGR_F_GetGeometryRef((OGRFeatureH)L.f[2].feat);
    for (size_t k = 0; k < NX * NY; k++) {
        double X, Y;
        ter_cell_centre(&g, k / NX, k % NX, &X, &Y);
        OGRGeometryH p = OGR_G_CreateGeometry(wkbPoint);
        OGR_G_SetPoint_2D(p, 0, X, Y);
        double d = OGR_G_Distance(line, p);
        OGR_G_DestroyGeometry(p);
        near += d <= h;
        if (fabs(d - h) > 1e-3 && mask[k] != (d <= h))
            fail_msg("cell %zu: distance %.6f m, width/2 %.1f m, marked %d", k, d, h, mask[k]);
    }
    assert_true(n > 30);
    assert_int_equal(n, near);
    assert_int_equal(vec_rasterize(&L, 2, -1, &g, mask, 1), -1);
    ter_free(&g);
    vec_free(&L);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_polygon_centres),
        cmocka_unit_test(test_shared_edges),
        cmocka_unit_test(test_multipolygon_overlap),
        cmocka_unit_test(test_line_band),
    };
    return cmocka_run_group_tests(tests, group_setup, tmpdir_teardown);
}
