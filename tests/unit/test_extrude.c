/* Unit tests for spate-extrude (stages/extrude/bathymetry.c and extrude.c, compiled in here):
 * the thalweg bathymetry on a synthetic flat lake (the V valley against its closed form, the
 * volume correction to 1 %), the flat-lake level, and extrude_build on grids filled in code with
 * GeoJSON polygons: volumes, regions, dams, names, and the errors of bad inputs. */
#include "../../stages/extrude/bathymetry.c"
#include "../../stages/extrude/extrude.c"

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <cpl_conv.h>
#include <ogr_srs_api.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "test_util.h"

static char *utm_wkt; /* EPSG:32632 */

static int group_setup(void **state) {
    (void)state;
    if (tmpdir_make("extrude")) return -1;
    log_init("test");
    OGRSpatialReferenceH srs = OSRNewSpatialReference(NULL);
    if (OSRImportFromEPSG(srs, 32632) != OGRERR_NONE || OSRExportToWkt(srs, &utm_wkt) != OGRERR_NONE)
        return -1;
    OSRDestroySpatialReference(srs);
    return 0;
}

static int group_teardown(void **state) {
    VSIFree(utm_wkt);
    return tmpdir_teardown(state);
}

/* ------------------------------------------------------------ the synthetic lake
 * 60 x 30 cells of 10 m, x from 1000, y from 5000 down. Lake: columns 10..49, rows 5..24 (a
 * 400 m x 200 m rectangle) at z = 100, the rest at 110; the dam toe at column 5, rows 14-15, at
 * z = 80. The thalweg runs along the lake's centre line y = 4850 from the toe (1055, 4850) to
 * the east shore (1500, 4850). */
#define NX 60
#define NY 30
#define C0 10
#define C1 49
#define R0 5
#define R1 24

static void lake_grid(ter_grid *t, uint8_t *where, int dam_column) {
    const double gt[6] = {1000, 10, 0, 5000, 0, -10};
    assert_int_equal(ter_alloc(t, NX, NY, gt), 0);
    for (size_t r = 0; r < NY; r++)
        for (size_t c = 0; c < NX; c++) {
            int in = r >= R0 && r <= R1 && c >= C0 && c <= C1;
            t->z[r * NX + c] = in ? 100 : 110;
            where[r * NX + c] = in ? BATHY_IN : BATHY_OUT;
            if (dam_column && (int)c == C0 - 1 && r >= R0 && r <= R1) where[r * NX + c] = BATHY_DAM;
        }
    t->z[14 * NX + 5] = t->z[15 * NX + 5] = 80;
}

static const bathy_params lake_params = {100, 0.05, {1055, 4850, 1500, 4850}, 0};

/* The closed form of the V valley for an interior lake cell (r, c): the coast on P's normal is
 * the shore row on its side at |d| = 95 m, so z = z_int + |d| / 95 (100 - z_int) with
 * z_int = 80 + min(s / 445, 1) 20, s = X - 1055, d = Y - 4850. */
static double valley(size_t r, size_t c) {
    double X = 1000 + ((double)c + 0.5) * 10, Y = 5000 - ((double)r + 0.5) * 10;
    double s = X - 1055, d = Y - 4850;
    double zi = 80 + fmin(s / 445, 1) * 20;
    return zi + fabs(d) / 95 * (100 - zi);
}

static double lake_volume(const ter_grid *t) {
    double v = 0;
    for (size_t r = R0; r <= R1; r++)
        for (size_t c = C0; c <= C1; c++) v += (100 - t->z[r * NX + c]) * 100;
    return v;
}

static void test_valley(void **state) {
    (void)state;
    ter_grid t;
    uint8_t where[NX * NY];
    lake_grid(&t, where, 0);
    bathy_result res;
    assert_int_equal(bathy_thalweg(&t, where, &lake_params, "lake", &res), 0);
    assert_int_equal(res.lake_cells, 40 * 20);
    assert_int_equal(res.coast_cells, 2 * 40 + 2 * 18);
    assert_true(res.z_down == 80);
    double v = 0;
    for (size_t r = R0; r <= R1; r++)
        for (size_t c = C0; c <= C1; c++) {
            int coast = r == R0 || r == R1 || c == C0 || c == C1;
            double want = coast ? 100 : valley(r, c);
            double got = t.z[r * NX + c];
            if (fabs(got - want) > 1e-9) fail_msg("cell %zu %zu: z %.12g, expected %.12g", r, c, got, want);
            v += (100 - want) * 100;
        }
    /* the deepest cells are next to the thalweg near the dam, the valley is symmetric */
    assert_true(t.z[14 * NX + 11] < t.z[10 * NX + 11]);
    assert_true(fabs(t.z[14 * NX + 20] - t.z[15 * NX + 20]) < 1e-12);
    assert_true(fabs(res.volume_raw - v) <= 1e-9 * v);
    assert_true(res.volume == res.volume_raw);
    /* outside the lake nothing changed */
    assert_true(t.z[0] == 110 && t.z[14 * NX + 5] == 80);
    ter_free(&t);
}

/* With the dam at the lake's west end, the first lake column is no shore: the valley runs deep
 * up to the dam. */
static void test_valley_dam_is_no_shore(void **state) {
    (void)state;
    ter_grid t;
    uint8_t where[NX * NY];
    lake_grid(&t, where, 1);
    bathy_result res;
    assert_int_equal(bathy_thalweg(&t, where, &lake_params, "lake", &res), 0);
    assert_int_equal(res.coast_cells, 2 * 40 + 18);
    assert_true(fabs(t.z[14 * NX + C0] - valley(14, C0)) < 1e-9);
    assert_true(t.z[14 * NX + C0] < 90);
    ter_free(&t);
}

static void correct_to(double factor) {
    ter_grid t;
    uint8_t where[NX * NY];
    lake_grid(&t, where, 0);
    bathy_result res;
    assert_int_equal(bathy_thalweg(&t, where, &lake_params, "lake", NULL), 0);
    double v0 = lake_volume(&t);
    ter_free(&t);
    lake_grid(&t, where, 0);
    bathy_params p = lake_params;
    p.volume = factor * v0;
    assert_int_equal(bathy_thalweg(&t, where, &p, "lake", &res), 0);
    double v = lake_volume(&t);
    if (fabs(v - p.volume) > 0.01 * p.volume)
        fail_msg("corrected volume %g, wanted %g (raw %g)", v, p.volume, v0);
    assert_true(fabs(res.volume - p.volume) <= 1e-6 * p.volume);
    assert_true(fabs(res.volume_raw - v0) <= 1e-9 * v0);
    for (size_t i = 0; i < NX * NY; i++) assert_true(t.z[i] <= 110);
    for (size_t r = R0; r <= R1; r++)
        for (size_t c = C0; c <= C1; c++) assert_true(t.z[r * NX + c] <= 100);
    ter_free(&t);
}

static void test_volume_correction(void **state) {
    (void)state;
    correct_to(1.5); /* deeper */
    correct_to(0.5); /* shallower: the shore cells reach the surface and are clamped */
    correct_to(0.05);
}

static void test_bathy_errors(void **state) {
    (void)state;
    ter_grid t;
    uint8_t where[NX * NY];
    lake_grid(&t, where, 0);
    bathy_params p = lake_params;
    p.thalweg[2] = p.thalweg[0], p.thalweg[3] = p.thalweg[1];
    assert_int_equal(bathy_thalweg(&t, where, &p, "lake", NULL), -1);
    p = lake_params;
    p.thalweg[0] = 0; /* outside the grid */
    assert_int_equal(bathy_thalweg(&t, where, &p, "lake", NULL), -1);
    p = lake_params;
    p.thalweg[0] = 1205; /* inside the lake: no drop */
    assert_int_equal(bathy_thalweg(&t, where, &p, "lake", NULL), -1);
    p = lake_params;
    p.level = 90; /* no cell at the surface */
    t.z[14 * NX + 5] = 50;
    assert_int_equal(bathy_thalweg(&t, where, &p, "lake", NULL), -1);
    for (size_t i = 0; i < NX * NY; i++)
        if (where[i]) assert_true(t.z[i] == 100);
    ter_free(&t);
}

static void test_flat_level(void **state) {
    (void)state;
    ter_grid t;
    uint8_t where[NX * NY];
    lake_grid(&t, where, 0);
    /* the surface with a little noise, and a shore band that is not flat */
    for (size_t i = 0; i < NX * NY; i++)
        if (where[i]) t.z[i] = 100 + 0.01 * (double)(i % 3) - 0.01;
    for (size_t c = C0; c <= C1; c++) t.z[R0 * NX + c] = 101 + 0.1 * (double)c;
    double level;
    assert_int_equal(bathy_flat_level(&t, where, 0.05, &level), 0);
    assert_true(fabs(level - 100) < 0.005);
    memset(where, 0, sizeof where);
    assert_int_equal(bathy_flat_level(&t, where, 0.05, &level), -1);
    ter_free(&t);
}

/* ------------------------------------------------------------ extrude_build
 * A 12 x 12 grid of 10 m cells in EPSG:32632, x 500000..500120, y 5000000 down to 4999880:
 * z = 100 + column (a slope rising east), with polygons written as GeoJSON. */
static void small_terrain(ter_grid *t) {
    const double gt[6] = {500000, 10, 0, 5000000, 0, -10};
    assert_int_equal(ter_alloc(t, 12, 12, gt), 0);
    for (size_t r = 0; r < 12; r++)
        for (size_t c = 0; c < 12; c++) t->z[r * 12 + c] = 100 + (double)c;
    t->crs_wkt = strdup(utm_wkt);
    t->source_crs_wkt = strdup(utm_wkt);
    t->origin[0] = 500000;
    t->origin[1] = 4999880;
}

/* Writes a GeoJSON file of rectangles: each "x0 y0 x1 y1 props" in map coordinates. */
static void geojson(const char *name, const char *const *rects, int n, char *path, size_t cap) {
    path_in(path, cap, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "{\"type\":\"FeatureCollection\",\"crs\":{\"type\":\"name\",\"properties\":"
               "{\"name\":\"urn:ogc:def:crs:EPSG::32632\"}},\"features\":[");
    for (int i = 0; i < n; i++) {
        double x0, y0, x1, y1;
        int used = 0;
        assert_int_equal(sscanf(rects[i], "%lf %lf %lf %lf %n", &x0, &y0, &x1, &y1, &used), 4);
        fprintf(f, "%s{\"type\":\"Feature\",\"properties\":{%s},\"geometry\":{\"type\":\"Polygon\","
                   "\"coordinates\":[[[%.10g,%.10g],[%.10g,%.10g],[%.10g,%.10g],[%.10g,%.10g],"
                   "[%.10g,%.10g]]]}}",
                i ? "," : "", rects[i] + used, x0, y0, x1, y0, x1, y1, x0, y1, x0, y0);
    }
    fprintf(f, "]}\n");
    fclose(f);
}

static case_t cs;

static void base_case(void) {
    case_defaults(&cs);
    case_set_dim(&cs, 3);
    cs.dx = 10;
    cs.t_end = 1;
    path_in(cs.path, sizeof cs.path, "case.ini");
}

static case_water *add_water(const char *name, const char *file) {
    case_water *w = &cs.water[cs.nwater++];
    memset(w, 0, sizeof *w);
    snprintf(w->name, sizeof w->name, "%s", name);
    snprintf(w->polygons, sizeof w->polygons, "%s", file);
    strcpy(w->level_attribute, "level");
    w->lake_eps = 0.05;
    w->line = 7;
    return w;
}

/* Runs extrude_build with stderr captured in errbuf. */
static int build(const ter_grid *t, scene_t *s) {
    capture_begin();
    int rc = extrude_build(&cs, t, s);
    capture_end();
    return rc;
}

static void build_fails(const ter_grid *t, const char *const *want, int nwant) {
    scene_t s;
    if (build(t, &s) == 0) {
        scene_free(&s);
        fail_msg("expected an error '%s'", want[0]);
    }
    for (int i = 0; i < nwant; i++)
        if (!strstr(errbuf, want[i])) fail_msg("expected '%s' in: %s", want[i], errbuf);
    assert_null(s.level);
    assert_int_equal(s.nbodies, 0);
}

/* Volume = sum over the cells in the polygon below the level of (level - z) x area, computed
 * here from the grid; a region digs, a dam stays dry. */
static void test_build_volume_region_dam(void **state) {
    (void)state;
    ter_grid t;
    small_terrain(&t);
    char lake[200], reg[200], dam[200];
    /* lake: columns 1..8, rows 2..9 at level 105 (cells of columns 1..4 are below it) */
    const char *lr[] = {"500010 4999900 500090 4999980 \"name\":\"north\""};
    geojson("lake.geojson", lr, 1, lake, sizeof lake);
    /* region: column 2, rows 2..9 dug to 95 */
    const char *rr[] = {"500020 4999900 500030 4999980 \"id\":1"};
    geojson("region.geojson", rr, 1, reg, sizeof reg);
    /* dam: column 1 */
    const char *dr[] = {"500010 4999900 500020 4999980 "};
    geojson("dam.geojson", dr, 1, dam, sizeof dam);
    base_case();
    case_water *w = add_water("lake", lake);
    w->has_level = 1;
    w->level = 105;
    cs.nregions = 1;
    strcpy(cs.regions[0].name, "dig");
    strcpy(cs.regions[0].polygons, reg);
    cs.regions[0].z = 95;
    cs.ndams = 1;
    strcpy(cs.dams[0].name, "dam");
    strcpy(cs.dams[0].polygons, dam);

    scene_t s;
    if (build(&t, &s) != 0) fail_msg("build failed: %s", errbuf);
    double want = 0;
    int cells = 0;
    for (size_t r = 2; r <= 9; r++)
        for (size_t c = 2; c <= 8; c++) {
            double z = c == 2 ? 95 : 100 + (double)c;
            if (z < 105) want += (105 - z) * 100, cells++;
        }
    assert_int_equal(s.nbodies, 1);
    assert_string_equal(s.bodies[0].name, "lake/north");
    assert_int_equal(s.bodies[0].cells, cells);
    assert_true(fabs(s.bodies[0].volume - want) <= 1e-9 * want);
    assert_true(s.bodies[0].level == 105 && s.bodies[0].area == cells * 100.0);
    for (size_t r = 0; r < 12; r++)
        for (size_t c = 0; c < 12; c++) {
            size_t i = r * 12 + c;
            int in = r >= 2 && r <= 9;
            assert_true(s.t.z[i] == (in && c == 2 ? 95 : t.z[i]));
            assert_int_equal(s.dam[i], in && c == 1);
            int wet = in && c >= 2 && c <= 4;
            assert_int_equal(s.body[i], wet ? 0 : -1);
            assert_true(wet ? s.level[i] == 105 : isnan(s.level[i]));
        }
    assert_true(t.z[2 * 12 + 2] == 102); /* the input terrain is not changed */
    scene_free(&s);

    /* the write records every input */
    char out[200];
    path_in(out, sizeof out, "scene.h5");
    char tp[200];
    path_in(tp, sizeof tp, "terrain.h5");
    assert_int_equal(ter_write_file(tp, &t, NULL), 0);
    write_text(cs.path, "; case\n");
    assert_int_equal(build(&t, &s), 0);
    assert_int_equal(extrude_write(&cs, tp, &s, out), 0);
    scene_free(&s);
    hid_t h = h5f_open(out, "scene", 1);
    char *inputs = NULL;
    assert_int_equal(h5f_attr_get_str(h, ".", "inputs", &inputs), 0);
    h5f_close(h);
    assert_non_null(strstr(inputs, "terrain sha="));
    assert_non_null(strstr(inputs, "case sha="));
    assert_non_null(strstr(inputs, "water:lake sha="));
    assert_non_null(strstr(inputs, "region:dig sha="));
    assert_non_null(strstr(inputs, "dam:dam sha="));
    free(inputs);
    ter_free(&t);
}

/* Levels from an attribute, one body per feature; a missing attribute lists the fields. */
static void test_build_attribute_levels(void **state) {
    (void)state;
    ter_grid t;
    small_terrain(&t);
    char lake[200];
    const char *lr[] = {"500000 4999960 500040 4999990 \"level\":103",
                        "500000 4999900 500040 4999930 \"level\":\"102.5\""};
    geojson("two.geojson", lr, 2, lake, sizeof lake);
    base_case();
    add_water("ponds", lake);
    scene_t s;
    if (build(&t, &s) != 0) fail_msg("build failed: %s", errbuf);
    assert_int_equal(s.nbodies, 2);
    assert_string_equal(s.bodies[0].name, "ponds/0");
    assert_string_equal(s.bodies[1].name, "ponds/1");
    assert_true(s.bodies[0].level == 103 && s.bodies[1].level == 102.5);
    /* 3 rows x columns 0..2 below 103; 3 rows x columns 0..2 below 102.5 */
    assert_int_equal(s.bodies[0].cells, 9);
    assert_true(fabs(s.bodies[0].volume - 3 * (3 + 2 + 1) * 100.0) < 1e-9);
    assert_true(fabs(s.bodies[1].volume - 3 * (2.5 + 1.5 + 0.5) * 100.0) < 1e-9);
    scene_free(&s);

    const char *nr[] = {"500000 4999960 500040 4999990 \"depth\":3,\"name\":\"a\""};
    geojson("nolevel.geojson", nr, 1, lake, sizeof lake);
    base_case();
    add_water("ponds", lake);
    const char *want[] = {"nolevel.geojson", "feature 'a'", "unknown vector attribute 'level'",
                          "(fields: depth, name)", "[water:ponds]"};
    build_fails(&t, want, 5);
    ter_free(&t);
}

static void test_build_errors(void **state) {
    (void)state;
    ter_grid t;
    small_terrain(&t);
    char p[200];
    /* outside the DEM */
    const char *out[] = {"600000 4999900 600050 4999950 "};
    geojson("far.geojson", out, 1, p, sizeof p);
    base_case();
    add_water("lake", p)->has_level = 1;
    cs.water[0].level = 105;
    const char *w1[] = {"far.geojson", "feature #0", "outside the DEM", "x 600000..600050",
                        "terrain x 500000..500120"};
    build_fails(&t, w1, 5);
    /* level below the terrain */
    const char *low[] = {"500050 4999900 500100 4999950 "};
    geojson("low.geojson", low, 1, p, sizeof p);
    base_case();
    add_water("lake", p)->has_level = 1;
    cs.water[0].level = 101;
    const char *w2[] = {"low.geojson", "level 101 m is below the terrain everywhere",
                        "lowest terrain 105 m"};
    build_fails(&t, w2, 3);
    /* missing vector file */
    base_case();
    path_in(p, sizeof p, "missing.geojson");
    add_water("lake", p)->has_level = 1;
    const char *w3[] = {"missing.geojson", "cannot open"};
    build_fails(&t, w3, 2);
    /* overlapping bodies */
    const char *ov[] = {"500000 4999900 500050 4999950 \"name\":\"a\"",
                        "500030 4999900 500080 4999950 \"name\":\"b\""};
    geojson("overlap.geojson", ov, 2, p, sizeof p);
    base_case();
    add_water("lake", p)->has_level = 1;
    cs.water[0].level = 110;
    const char *w4[] = {"water body 'lake/b' overlaps water body 'lake/a'"};
    build_fails(&t, w4, 1);
    /* thalweg bathymetry without a thalweg */
    base_case();
    add_water("lake", p)->bathymetry = CASE_BATHY_THALWEG;
    const char *w5[] = {"bathymetry = thalweg needs thalweg = x0 y0 x1 y1"};
    build_fails(&t, w5, 1);
    ter_free(&t);
}

/* A body next to NaN cells is fine (they are walls); a polygon mostly on NaN cells warns. */
static void test_build_nan_cells(void **state) {
    (void)state;
    ter_grid t;
    small_terrain(&t);
    for (size_t r = 0; r < 12; r++)
        for (size_t c = 0; c < 3; c++)
            if (r != 5) t.z[r * 12 + c] = NAN;
    char p[200];
    const char *lr[] = {"500000 4999900 500030 4999990 \"level\":105"}; /* columns 0..2 */
    geojson("nan.geojson", lr, 1, p, sizeof p);
    base_case();
    add_water("lake", p);
    scene_t s;
    if (build(&t, &s) != 0) fail_msg("build failed: %s", errbuf);
    if (!strstr(errbuf, "24 of its 27 cells have no terrain (NaN)")) fail_msg("no warning: %s", errbuf);
    assert_int_equal(s.bodies[0].cells, 3);
    assert_true(fabs(s.bodies[0].volume - 1200) < 1e-9); /* (5 + 4 + 3) x 100 on row 5 */
    scene_free(&s);
    ter_free(&t);
}

/* mode = flat_lake with the thalweg bathymetry and a volume, through extrude_build: the level is
 * the flat surface, only the lake cells are wet, and the body holds the volume asked for. */
static void test_build_flat_lake(void **state) {
    (void)state;
    ter_grid t;
    small_terrain(&t);
    /* a flat lake at 104 on columns 2..9, rows 3..8; the dam toe west of it at (0, 5-6) z = 90 */
    for (size_t r = 3; r <= 8; r++)
        for (size_t c = 2; c <= 9; c++) t.z[r * 12 + c] = 104;
    t.z[5 * 12 + 0] = t.z[6 * 12 + 0] = 90;
    char p[200];
    const char *lr[] = {"500018 4999908 500102 4999972 \"name\":\"res\""};
    geojson("flat.geojson", lr, 1, p, sizeof p);
    base_case();
    case_water *w = add_water("lake", p);
    w->mode = CASE_WATER_FLAT_LAKE;
    /* without bathymetry: a flat surface has no depth */
    const char *want[] = {"below the terrain everywhere", "set bathymetry = thalweg"};
    build_fails(&t, want, 2);
    w->bathymetry = CASE_BATHY_THALWEG;
    w->has_thalweg = 1;
    const double th[4] = {500005, 4999940, 500100, 4999940};
    memcpy(w->thalweg, th, sizeof th);
    w->volume = 5000;
    scene_t s;
    if (build(&t, &s) != 0) fail_msg("build failed: %s", errbuf);
    assert_int_equal(s.nbodies, 1);
    assert_true(fabs(s.bodies[0].level - 104) < 1e-12);
    assert_true(fabs(s.bodies[0].volume - 5000) <= 0.01 * 5000);
    for (size_t i = 0; i < 144; i++)
        if (s.body[i] >= 0) {
            size_t r = i / 12, c = i % 12;
            assert_true(r >= 3 && r <= 8 && c >= 2 && c <= 9);
            assert_true(s.t.z[i] < 104);
        }
    scene_free(&s);
    ter_free(&t);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_valley),
        cmocka_unit_test(test_valley_dam_is_no_shore),
        cmocka_unit_test(test_volume_correction),
        cmocka_unit_test(test_bathy_errors),
        cmocka_unit_test(test_flat_level),
        cmocka_unit_test(test_build_volume_region_dam),
        cmocka_unit_test(test_build_attribute_levels),
        cmocka_unit_test(test_build_errors),
        cmocka_unit_test(test_build_nan_cells),
        cmocka_unit_test(test_build_flat_lake),
    };
    return cmocka_run_group_tests(tests, group_setup, group_teardown);
}
