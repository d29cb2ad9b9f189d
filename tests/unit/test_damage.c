/* Unit tests for spate-damage (the stage files but main.c, compiled in here): the substation
 * model against the check values of docs/notes/sphera-chain.md (Vu, the outage start at
 * 0.2552 m, EOT over a series with the restoration window), the type names, the JRC curves file
 * (interpolation, clamping, errors with file:line), the cell weights of polygons (half cells,
 * a triangle, holes, overlapping parts, a thin polygon) and dmg_run on a tiny grid (outputs,
 * errors naming the feature, outputs unchanged after an error). */
#include "../../stages/damage/cells.c"
#include "../../stages/damage/curves.c"
#include "../../stages/damage/damage.c"
#include "../../stages/damage/output.c"
#include "../../stages/damage/style.c"
#include "../../stages/damage/substations.c"

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <cpl_conv.h>
#include <libgen.h>
#include <math.h>
#include <ogr_srs_api.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "test_util.h"

static char *utm_wkt; /* EPSG:32632 */

static int group_setup(void **state) {
    (void)state;
    if (tmpdir_make("damage")) return -1;
    log_init("test");
    OGRSpatialReferenceH srs = OSRNewSpatialReference(NULL);
    if (OSRImportFromEPSG(srs, 32632) != OGRERR_NONE ||
        OSRExportToWkt(srs, &utm_wkt) != OGRERR_NONE)
        return -1;
    OSRDestroySpatialReference(srs);
    return 0;
}

static int group_teardown(void **state) {
    CPLFree(utm_wkt);
    return tmpdir_teardown(state);
}

/* writes text to tmpdir/name */
static void write_file(const char *name, const char *text) {
    char p[200];
    path_in(p, sizeof p, name);
    write_text(p, text);
}

static void expect_in_err(const char *want) {
    if (!strstr(errbuf, want)) fail_msg("expected '%s' in: %s", want, errbuf);
}

/* the [damage] defaults as case.c fills them */
static void case_defaults_damage_like(case_damage *d) {
    static case_t c;
    case_defaults(&c);
    *d = c.damage;
}

static dmg_sub_model default_model(void) {
    case_damage d;
    case_defaults_damage_like(&d);
    dmg_sub_model m;
    dmg_sub_model_from_case(&d, &m);
    return m;
}

/* ---- the substation model */

/* The notes' check values, to the printed digits; 0.15 from 10 m on, 0 when dry. */
static void test_vu_check_values(void **state) {
    (void)state;
    assert_true(fabs(dmg_vu(0.25) - 0.00448) < 5e-6);
    assert_true(fabs(dmg_vu(1) - 0.01977) < 5e-6);
    assert_true(fabs(dmg_vu(3) - 0.05854) < 5e-6);
    assert_true(fabs(dmg_vu_poly(10) - 0.14998) < 5e-6);
    assert_true(dmg_vu(10) == 0.15);
    assert_true(dmg_vu(25) == 0.15);
    assert_true(dmg_vu(0) == 0);
    assert_true(dmg_vu(-0.5) == 0);
    assert_true(dmg_vu(NAN) == 0);
    /* increasing over the fitted range */
    for (double y = 0.1; y < 9.5; y += 0.1) assert_true(dmg_vu(y) > dmg_vu(y - 0.1));
}

/* POS = 1.92 Y below 0.52 m, 1 above; the outage starts once POS > 0.49, at Y = 0.2552 m. */
static void test_pos_and_outage_start(void **state) {
    (void)state;
    dmg_sub_model m = default_model();
    assert_true(dmg_pos(&m, 0) == 0);
    assert_true(dmg_pos(&m, NAN) == 0);
    assert_true(fabs(dmg_pos(&m, 0.1) - 0.192) < 1e-12);
    assert_true(dmg_pos(&m, 0.52) == 1);
    assert_true(dmg_pos(&m, 3) == 1);
    double y0 = m.eos_threshold / m.pos_slope;
    assert_true(fabs(y0 - 0.2552) < 5e-5);
    /* just below / above the start depth, one time step: out or not */
    double t[1] = {0}, y[1];
    dmg_sub_result r;
    int eos;
    y[0] = 0.2550;
    dmg_sub_series(&m, 1, t, y, 1, NULL, NULL, &eos, NULL, NULL, NULL, &r);
    assert_int_equal(eos, 0);
    y[0] = 0.2554;
    dmg_sub_series(&m, 1, t, y, 1, NULL, NULL, &eos, NULL, NULL, NULL, &r);
    assert_int_equal(eos, 1);
    assert_true(r.eot == 0); /* one time: no interval */
}

/* Hourly series over 20 h: a flood at 2-3 h keeps the substation out for 11 h after the last
 * exceedance (restored at 14 h: EOS = 0 from 15 h), a second one at 17 h starts a new outage. */
static void test_eot_restoration_window(void **state) {
    (void)state;
    dmg_sub_model m = default_model();
    double t[21], y[21], ymax[21], pos[21], eot[21], vu[21], dm[21];
    int eos[21];
    for (int k = 0; k <= 20; k++) {
        t[k] = 3600.0 * k;
        y[k] = k == 1 ? 0.1 : k == 2 ? 0.3 : k == 3 ? 1.0 : k == 4 ? 0.2 : k == 17 ? 0.4 : 0;
    }
    dmg_sub_result r;
    dmg_sub_series(&m, 41000, t, y, 21, ymax, pos, eos, eot, vu, dm, &r);
    for (int k = 0; k <= 20; k++) {
        int want = (k >= 2 && k <= 14) || k >= 17;
        if (eos[k] != want) fail_msg("EOS at %d h: %d, expected %d", k, eos[k], want);
    }
    /* EOT: dt = 1 h for every time with EOS = 1 */
    assert_true(eot[1] == 0);
    assert_true(eot[2] == 3600);
    assert_true(eot[14] == 13 * 3600.0);
    assert_true(eot[16] == 13 * 3600.0);
    assert_true(eot[20] == (13 + 4) * 3600.0);
    assert_true(r.eot == 17 * 3600.0);
    assert_int_equal(r.outages, 2);
    assert_true(r.out_from == 7200);
    assert_true(r.restored == 17 * 3600.0 + 11 * 3600.0);
    assert_int_equal(r.out_at_end, 1);
    /* running maximum, Vu and damage from it */
    assert_true(ymax[2] == 0.3 && ymax[5] == 1.0 && ymax[20] == 1.0);
    assert_true(r.ymax == 1.0 && r.t_ymax == 3 * 3600.0);
    assert_true(fabs(vu[20] - 0.01977) < 5e-6);
    assert_true(fabs(dm[20] - 41000 * dmg_vu(1.0)) < 1e-9);
    assert_true(fabs(r.damage - 41000 * dmg_vu(1.0)) < 1e-9);
    assert_true(fabs(pos[1] - 0.192) < 1e-12);
}

/* Each time stands for the interval ending at it; the first counts t1 - t0, a short last
 * interval its own length. A shorter window (restoration_h) drops the outage sooner. */
static void test_eot_intervals(void **state) {
    (void)state;
    dmg_sub_model m = default_model();
    double t[4] = {0, 600, 1200, 1500}, y[4] = {0.3, 0.3, 0.3, 0.3}, eot[4];
    dmg_sub_result r;
    dmg_sub_series(&m, 1, t, y, 4, NULL, NULL, NULL, eot, NULL, NULL, &r);
    assert_true(eot[0] == 600 && eot[1] == 1200 && eot[2] == 1800 && eot[3] == 2100);
    m.restoration_s = 700; /* out at 0 s, restored at 700 s */
    double y2[4] = {0.3, 0, 0, 0};
    int eos[4];
    dmg_sub_series(&m, 1, t, y2, 4, NULL, NULL, eos, eot, NULL, NULL, &r);
    assert_true(eos[0] == 1 && eos[1] == 1 && eos[2] == 0 && eos[3] == 0);
    assert_true(r.eot == 1200 && r.restored == 700 && r.out_at_end == 0);
    /* dry all along */
    double y3[4] = {0};
    dmg_sub_series(&m, 1, t, y3, 4, NULL, NULL, NULL, NULL, NULL, NULL, &r);
    assert_true(r.eot == 0 && isnan(r.out_from) && isnan(r.restored) && isnan(r.t_ymax));
    assert_int_equal(r.outages, 0);
}

static void test_sub_types(void **state) {
    (void)state;
    assert_int_equal(dmg_sub_type("HV"), DMG_HV);
    assert_int_equal(dmg_sub_type("mv"), DMG_MV);
    assert_int_equal(dmg_sub_type(" Lv "), DMG_LV);
    assert_int_equal(dmg_sub_type("1"), DMG_HV);
    assert_int_equal(dmg_sub_type("2.0"), DMG_MV);
    assert_int_equal(dmg_sub_type("3"), DMG_LV);
    assert_int_equal(dmg_sub_type("4"), -1);
    assert_int_equal(dmg_sub_type("HVX"), -1);
    assert_int_equal(dmg_sub_type(""), -1);
    assert_int_equal(dmg_sub_type("1x"), -1);
}

/* ---- curves */

static void curves_path(char *buf, size_t cap) {
    char here[512];
    snprintf(here, sizeof here, "%s", __FILE__);
    snprintf(buf, cap, "%s/../../data/damage/jrc_europe.csv", dirname(here));
}

/* The shipped JRC file: header, classes, linear interpolation, clamping. */
static void test_curves_jrc(void **state) {
    (void)state;
    char p[700];
    curves_path(p, sizeof p);
    dmg_curves cv;
    assert_int_equal(dmg_curves_read(p, &cv), 0);
    assert_string_equal(cv.currency, "EUR");
    assert_string_equal(cv.price_year, "2010");
    assert_non_null(strstr(cv.source, "Huizinga"));
    int res = dmg_curves_find(&cv, " Residential "), tr = dmg_curves_find(&cv, "transport");
    assert_true(res >= 0 && tr >= 0);
    assert_int_equal(dmg_curves_find(&cv, "castle"), -1);
    assert_true(cv.cls[res].max_m2 == 842);
    assert_true(cv.cls[dmg_curves_find(&cv, "residential_landuse")].max_m2 == 168);
    assert_true(isnan(cv.cls[dmg_curves_find(&cv, "commercial")].max_m2));
    assert_true(fabs(dmg_curve_eval(&cv, res, 0.75) - 0.325) < 1e-12);
    assert_true(fabs(dmg_curve_eval(&cv, res, 0.5) - 0.25) < 1e-12);
    assert_true(fabs(dmg_curve_eval(&cv, res, 2.5) - 0.675) < 1e-12);
    assert_true(dmg_curve_eval(&cv, res, 6) == 1.0);
    assert_true(dmg_curve_eval(&cv, res, 9) == 1.0); /* clamped */
    assert_true(dmg_curve_eval(&cv, res, 0) == 0);
    assert_true(dmg_curve_eval(&cv, res, -1) == 0);
    assert_true(dmg_curve_eval(&cv, res, NAN) == 0);
    assert_true(fabs(dmg_curve_eval(&cv, tr, 2.5) - (0.8316 + 1) / 2) < 1e-12);
    char names[512];
    dmg_curves_names(&cv, names, sizeof names);
    assert_non_null(strstr(names, "residential, residential_landuse, commercial"));
    dmg_curves_free(&cv);
}

static void curves_fails(const char *text, const char *want1, const char *want2) {
    write_file("bad.csv", text);
    char p[200];
    path_in(p, sizeof p, "bad.csv");
    dmg_curves cv;
    capture_begin();
    int rc = dmg_curves_read(p, &cv);
    capture_end();
    assert_int_equal(rc, -1);
    expect_in_err(want1);
    if (want2) expect_in_err(want2);
}

#define HEAD "# c\nsource,test\ncurrency,EUR\nprice_year,2010\n"

static void test_curves_errors(void **state) {
    (void)state;
    curves_fails(HEAD "depth_m,a,b\nmax_damage_m2,1,2\n0,0,0\n0,0.5,0.5\n", "bad.csv:8:",
                 "not above the previous");
    curves_fails(HEAD "depth_m,a,b\nmax_damage_m2,1,2\n0,0,0\n1,0.5,1.5\n", "bad.csv:8:",
                 "class b: damage fraction '1.5' is not a number in [0, 1]");
    curves_fails(HEAD "depth_m,a,b\nmax_damage_m2,1,2\n0,0,0\n1,0.5\n", "bad.csv:8:",
                 "expected 3 values");
    curves_fails(HEAD "depth_m,a,b\nmax_damage_m2,1\n", "bad.csv:6:", "expected 2 values");
    curves_fails(HEAD "depth_m,a,b\nmax_damage_m2,x,2\n", "bad.csv:6:", "class a: maximum");
    curves_fails(HEAD "depth_m,a,b\n0,0,0\n", "bad.csv:6:", "expected the row 'max_damage_m2");
    curves_fails(HEAD "depth_m,a,b\nmax_damage_m2,1,2\n0,0,0\n", "bad.csv:", "at least 2");
    curves_fails(HEAD "depth_m,a,A\n", "bad.csv:5:", "class 'A' given twice");
    curves_fails("source,x\nprice_year,1\ndepth_m,a\n", "bad.csv:3:", "missing currency");
    curves_fails("colour,red\n", "bad.csv:1:", "unknown line 'colour'");
    curves_fails(HEAD "\n# only comments\n", "bad.csv:", "no header");
    curves_fails(HEAD "depth_m,a\nmax_damage_m2,1\n-1,0\n", "bad.csv:7:", "depth '-1'");
    dmg_curves cv;
    capture_begin();
    int rc = dmg_curves_read("/nonexistent/curves.csv", &cv);
    capture_end();
    assert_int_equal(rc, -1);
    expect_in_err("/nonexistent/curves.csv: cannot open");
    /* comments, blanks, NA and CRLF line ends are fine */
    write_file("ok.csv", HEAD "\r\ndepth_m, a ,b\r\n# mid\nmax_damage_m2,NA,2\r\n0,0,0\n2,1,0.5\n");
    char p[200];
    path_in(p, sizeof p, "ok.csv");
    assert_int_equal(dmg_curves_read(p, &cv), 0);
    assert_int_equal(cv.nclass, 2);
    assert_int_equal(cv.ndepth, 2);
    assert_string_equal(cv.cls[0].name, "a");
    assert_true(isnan(cv.cls[0].max_m2));
    assert_true(fabs(dmg_curve_eval(&cv, 1, 1) - 0.25) < 1e-12);
    dmg_curves_free(&cv);
}

/* ---- cell weights */

/* A 3 x 2 grid of 10 m cells, north-west corner (500000, 5000020). */
static const double gt10[6] = {500000, 10, 0, 5000020, 0, -10};

/* Reads one polygon feature given as GeoJSON coordinates ("[[[x,y],...]]" of a Polygon, or the
 * full geometry object when it starts with '{'). */
static void read_poly(const char *name, const char *geom, vec_layer *L) {
    char text[2048], p[200];
    snprintf(text, sizeof text,
             "{\"type\":\"FeatureCollection\",\"crs\":{\"type\":\"name\",\"properties\":"
             "{\"name\":\"urn:ogc:def:crs:EPSG::32632\"}},\"features\":[{\"type\":\"Feature\","
             "\"properties\":{\"name\":\"P\"},\"geometry\":%s%s%s}]}",
             geom[0] == '{' ? "" : "{\"type\":\"Polygon\",\"coordinates\":", geom,
             geom[0] == '{' ? "" : "}");
    write_file(name, text);
    path_in(p, sizeof p, name);
    assert_int_equal(vec_read(p, utm_wkt, L), 0);
}

/* The cells under one polygon (read_poly: name, geom) on the 3 x 2 grid gt10, in c. */
static void poly_cells(const char *name, const char *geom, dmg_cells *c) {
    vec_layer L;
    read_poly(name, geom, &L);
    assert_int_equal(dmg_cell_weights(&L, 0, 3, 2, gt10, c), 0);
    vec_free(&L);
}

static double weight_of(const dmg_cells *c, size_t cell) {
    for (size_t k = 0; k < c->n; k++)
        if (c->cell[k] == cell) return c->w[k];
    return 0;
}

static void test_cells_half_cell(void **state) {
    (void)state;
    dmg_cells c;
    /* the west half of cell (0, 0) */
    poly_cells("h1.geojson", "[[[500000,5000010],[500005,5000010],[500005,5000020],"
                             "[500000,5000020],[500000,5000010]]]", &c);
    assert_int_equal(c.n, 1);
    assert_true(fabs(weight_of(&c, 0) - 0.5) < 1e-12);
    assert_true(fabs(c.grid_area - 50) < 1e-9);
    dmg_cells_free(&c);
    /* cell (0, 0) and the west half of (0, 1): the mean is (d0 + d1 / 2) / 1.5 */
    poly_cells("h2.geojson", "[[[500000,5000010],[500015,5000010],[500015,5000020],"
                             "[500000,5000020],[500000,5000010]]]", &c);
    assert_int_equal(c.n, 2);
    assert_true(fabs(weight_of(&c, 0) - 1) < 1e-12 && fabs(weight_of(&c, 1) - 0.5) < 1e-12);
    double field[6] = {1.0, 0.4, 7, 7, 7, 7}, ws;
    assert_true(fabs(dmg_mean(&c, field, &ws) - 0.8) < 1e-12);
    assert_true(fabs(ws - 1.5) < 1e-12);
    assert_true(dmg_max(&c, field) == 1.0);
    field[0] = NAN; /* a cell without data drops out of the mean */
    assert_true(fabs(dmg_mean(&c, field, &ws) - 0.4) < 1e-12);
    dmg_cells_free(&c);
    /* the south-west triangle of cell (1, 2): half, exactly (straight edges) */
    poly_cells("h3.geojson", "[[[500020,5000000],[500030,5000000],[500020,5000010],"
                             "[500020,5000000]]]", &c);
    assert_int_equal(c.n, 1);
    assert_true(fabs(weight_of(&c, 1 * 3 + 2) - 0.5) < 1e-12);
    dmg_cells_free(&c);
}

static void test_cells_holes_parts_thin(void **state) {
    (void)state;
    dmg_cells c;
    /* the whole grid less a hole that is cell (0, 0) */
    poly_cells("k1.geojson", "[[[500000,5000000],[500030,5000000],[500030,5000020],"
                             "[500000,5000020],[500000,5000000]],[[500000,5000010],"
                             "[500010,5000010],[500010,5000020],[500000,5000020],"
                             "[500000,5000010]]]", &c);
    assert_int_equal(c.n, 5);
    assert_true(weight_of(&c, 0) == 0 && fabs(weight_of(&c, 4) - 1) < 1e-12);
    dmg_cells_free(&c);
    /* two overlapping squares over cell (0, 1): united, the weight stays 1 */
    poly_cells("k2.geojson", "{\"type\":\"MultiPolygon\",\"coordinates\":["
                             "[[[500010,5000010],[500020,5000010],[500020,5000020],"
                             "[500010,5000020],[500010,5000010]]],"
                             "[[[500012,5000010],[500020,5000010],[500020,5000020],"
                             "[500012,5000020],[500012,5000010]]]]}", &c);
    assert_int_equal(c.n, 1);
    assert_true(fabs(weight_of(&c, 1) - 1) < 1e-12);
    dmg_cells_free(&c);
    /* a sliver 0.1 m high between two sample lines: the cell under it */
    poly_cells("k3.geojson", "[[[500021,5000001.0],[500029,5000001.0],[500029,5000001.1],"
                             "[500021,5000001.1],[500021,5000001.0]]]", &c);
    assert_int_equal(c.n, 1);
    assert_true(fabs(weight_of(&c, 5) - 0.008) < 1e-9);
    dmg_cells_free(&c);
    /* off the grid: no cell; an unaligned square: within the sampling bound */
    poly_cells("k4.geojson", "[[[600000,5000000],[600010,5000000],[600010,5000010],"
                             "[600000,5000010],[600000,5000000]]]", &c);
    assert_int_equal(c.n, 0);
    poly_cells("k5.geojson", "[[[500001,5000001],[500009,5000001],[500009,5000009],"
                             "[500001,5000009],[500001,5000001]]]", &c);
    assert_true(fabs(c.grid_area - 64) <= c.area_tol);
    assert_true(c.area_tol < 0.1 * 64);
    dmg_cells_free(&c);
}

/* ---- the run */

/* A 3 x 2 grid: max_depth 1.0 0.4 0 / 0 0 0; a series of 3 times. */
static void write_grids(const char *name) {
    grd_set g;
    assert_int_equal(grd_alloc(&g, 3, 2, gt10), 0);
    double md[6] = {1.0, 0.4, 0, 0, 0, 0};
    for (int i = 0; i < 6; i++) {
        g.field[GRD_MAX_DEPTH][i] = md[i];
        g.field[GRD_TERRAIN_Z][i] = 100;
    }
    g.field[GRD_TERRAIN_Z][5] = g.field[GRD_MAX_DEPTH][5] = NAN; /* cell (1, 2): no terrain */
    float d[3][6] = {{0, 0, 0, 0, 0, NAN}, {1.0f, 0.4f, 0, 0, 0, NAN}, {0.5f, 0, 0, 0, 0, NAN}},
          z[6] = {0};
    for (int k = 0; k < 3; k++) assert_int_equal(grd_append(&g, 600.0 * k, d[k], z, z), 0);
    g.crs_wkt = strdup(utm_wkt);
    char p[200];
    path_in(p, sizeof p, name);
    assert_int_equal(grd_write_file(p, &g, ""), 0);
    grd_free(&g);
}

static void feature_file(const char *name, const char *props, const char *ring) {
    char text[2048];
    snprintf(text, sizeof text,
             "{\"type\":\"FeatureCollection\",\"crs\":{\"type\":\"name\",\"properties\":"
             "{\"name\":\"urn:ogc:def:crs:EPSG::32632\"}},\"features\":["
             "{\"type\":\"Feature\",\"properties\":{\"name\":\"A\",%s},\"geometry\":"
             "{\"type\":\"Polygon\",\"coordinates\":[[[500000,5000010],[500015,5000010],"
             "[500015,5000020],[500000,5000020],[500000,5000010]]]}},"
             "{\"type\":\"Feature\",\"properties\":{\"name\":\"B\",%s},\"geometry\":"
             "{\"type\":\"Polygon\",\"coordinates\":[%s]}}]}",
             props, props, ring);
    write_file(name, text);
}

static const char *ring_ok = "[[500020,5000000],[500030,5000000],[500030,5000010],"
                             "[500020,5000010],[500020,5000000]]";

static case_t *run_case(void) {
    static case_t c;
    case_defaults(&c);
    path_in(c.path, sizeof c.path, "case.ini");
    c.damage.line = 1;
    return &c;
}

static int run(const case_t *c, const char *outdir) {
    char g[200], o[200], cv[700];
    path_in(g, sizeof g, "grids.h5");
    path_in(o, sizeof o, outdir);
    curves_path(cv, sizeof cv);
    capture_begin();
    int rc = dmg_run(c, g, o, cv);
    capture_end();
    return rc;
}

static char *slurp(const char *name) {
    char p[200];
    path_in(p, sizeof p, name);
    FILE *f = fopen(p, "r");
    if (!f) return NULL;
    static char buf[65536];
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    buf[n] = 0;
    fclose(f);
    return buf;
}

/* Runs the model into tmpdir/out (run), which must fail with want in the message. */
static void run_fails(const case_t *c, const char *out, const char *want) {
    assert_int_equal(run(c, out), -1);
    expect_in_err(want);
}

/* Substation A covers cell (0, 0) and half of (0, 1): Y(600 s) = (1 + 0.2) / 1.5 = 0.8;
 * B lies on cell (1, 2), which has no terrain: an error naming it. */
static void test_run_substations(void **state) {
    (void)state;
    write_grids("grids.h5");
    case_t *c = run_case();
    path_in(c->damage.substations, sizeof c->damage.substations, "subs.geojson");
    feature_file("subs.geojson", "\"type\":\"HV\"",
                 "[[500000,5000000],[500010,5000000],[500010,5000010],[500000,5000010],"
                 "[500000,5000000]]");
    assert_int_equal(run(c, "out"), 0);
    char *s = slurp("out/substations.csv");
    assert_non_null(s);
    assert_true(strncmp(s, "time_s,id,type,value,currency,", 30) == 0); /* the header first */
    assert_non_null(strstr(s, "\n600.000,A,HV,41000.00,EUR-2018 (HAZUS-MH via SPHERA),150.00,"
                              "0.8000,0.8000,1.0000,1,600.000,"));
    s = slurp("out/substations_summary.csv");
    assert_true(strncmp(s, "id,type,value,currency,", 23) == 0);
    assert_non_null(strstr(s, "\nA,HV,41000.00,EUR-2018 (HAZUS-MH via SPHERA),150.00,2,0.8000,600.000,"));
    assert_non_null(slurp("out/summary.md"));
    assert_non_null(slurp("out/assets.gpkg"));
    assert_null(slurp("out/buildings.csv"));
    char before[65536];
    snprintf(before, sizeof before, "%s", slurp("out/substations_summary.csv"));

    feature_file("subs.geojson", "\"type\":\"HV\"", ring_ok);
    run_fails(c, "out", "feature 'B' covers only grid cells without terrain");
    feature_file("subs.geojson", "\"type\":\"XV\"", ring_ok);
    run_fails(c, "out", "feature 'A': unknown substation type 'XV' in field 'type'");
    feature_file("subs.geojson", "\"kind\":\"HV\"", ring_ok);
    run_fails(c, "out", "feature 'A' has no field 'type'");
    feature_file("subs.geojson", "\"type\":\"HV\"",
                 "[[400000,5000000],[400010,5000000],[400010,5000010],[400000,5000000]]");
    run_fails(c, "out", "feature 'B' lies outside the grid");
    assert_string_equal(slurp("out/substations_summary.csv"), before);
    assert_null(slurp("out/substations.csv.tmp"));
    assert_null(slurp("out/assets.tmp.gpkg"));
}

/* Buildings: A (residential) mean max_depth 0.8 m -> 0.34 x 842 x 150 m2; an unknown class
 * names the feature and the known classes. */
static void test_run_buildings(void **state) {
    (void)state;
    write_grids("grids.h5");
    case_t *c = run_case();
    path_in(c->damage.buildings, sizeof c->damage.buildings, "blds.geojson");
    feature_file("blds.geojson", "\"class\":\"residential\"",
                 "[[500010,5000000],[500020,5000000],[500020,5000010],[500010,5000010],"
                 "[500010,5000000]]");
    assert_int_equal(run(c, "outb"), 0);
    char *s = slurp("outb/buildings.csv");
    assert_non_null(s);
    char want[200];
    snprintf(want, sizeof want,
             "\nA,residential,150.00,2,0.8000,1.0000,0.340000,842.00,%.2f,EUR 2010\n",
             0.34 * 842 * 150);
    assert_true(strncmp(s, "id,class,", 9) == 0); /* the header first */
    assert_non_null(strstr(s, want));
    assert_non_null(strstr(s, "\nB,residential,100.00,1,0.0000,0.0000,0.000000,842.00,0.00,EUR 2010\n"));
    feature_file("blds.geojson", "\"class\":\"castle\"", ring_ok);
    run_fails(c, "outb", "feature 'A': unknown class 'castle' in field 'class' (known classes of");
    expect_in_err("residential, residential_landuse, commercial");
    /* no asset file at all */
    c->damage.buildings[0] = 0;
    run_fails(c, "outb", "[damage] needs substations = FILE or buildings = FILE");
}

/* The damage style's classes: undefined damages get a class of their own (first, at the
 * renderer's NA value), then "no damage", then DMG_NCLASS equal classes whose last ends at the
 * largest damage exactly, so that the top feature is drawn; without an undefined damage no NA
 * class, and all damages 0 leave the "no damage" class alone. */
static void test_style_classes(void **state) {
    (void)state;
    dmg_class c[DMG_NCLASS + 2];
    const double d[] = {0, 810.43841583, NAN, 12.5};
    size_t n = dmg_classes(d, 4, "EUR", c);
    assert_int_equal(n, DMG_NCLASS + 2);
    assert_true(c[0].lower == DMG_NA_VALUE && c[0].upper == DMG_NA_VALUE);
    assert_true(c[1].lower == 0 && c[1].upper == 0);
    assert_string_equal(c[1].label, "no damage");
    assert_true(c[2].lower == 0);
    for (size_t k = 3; k < n; k++) assert_true(c[k].lower == c[k - 1].upper);
    assert_true(c[n - 1].upper == 810.43841583);
    assert_string_equal(c[n - 1].label, "608 - 810 EUR");
    assert_int_equal(dmg_classes(d, 2, "EUR", c), DMG_NCLASS + 1);
    const double zero[] = {0, 0};
    assert_int_equal(dmg_classes(zero, 2, "EUR", c), 1);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_vu_check_values),
        cmocka_unit_test(test_pos_and_outage_start),
        cmocka_unit_test(test_eot_restoration_window),
        cmocka_unit_test(test_eot_intervals),
        cmocka_unit_test(test_sub_types),
        cmocka_unit_test(test_curves_jrc),
        cmocka_unit_test(test_curves_errors),
        cmocka_unit_test(test_cells_half_cell),
        cmocka_unit_test(test_cells_holes_parts_thin),
        cmocka_unit_test(test_run_substations),
        cmocka_unit_test(test_run_buildings),
        cmocka_unit_test(test_style_classes),
    };
    return cmocka_run_group_tests(tests, group_setup, group_teardown);
}
