/* Unit tests for common/case.c: defaults, every key, every error class (with the message naming
 * file, line, section and key), continuation lines, and case_sound_speed. */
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

#include "case.h"
#include "log.h"
#include "test_util.h"

static char casepath[128];
static case_t cs; /* big: keep off the stack */

static int group_setup(void **state) {
    (void)state;
    if (tmpdir_make("case")) return -1;
    path_in(casepath, sizeof casepath, "case.ini");
    log_init("test");
    return 0;
}

/* Writes text to case.ini, loads it with stderr captured into errbuf; returns case_load's rc. */
static int load_text(const char *text) {
    write_text(casepath, text);
    capture_begin();
    int rc = case_load(casepath, &cs);
    capture_end();
    return rc;
}

/* Loads text, which must load without an error (else the test fails showing the message). */
static void load_ok(const char *text) {
    if (load_text(text) != 0) fail_msg("expected no error, got: %s", errbuf);
}

/* the message must contain "case.ini:<line>: " (line > 0) and `what` */
static void expect_error(const char *text, int line, const char *what) {
    int rc = load_text(text);
    if (rc != -1) fail_msg("expected an error '%s' for:\n%s", what, text);
    char loc[64];
    if (line > 0) snprintf(loc, sizeof loc, "case.ini:%d: ", line);
    else snprintf(loc, sizeof loc, "case.ini: ");
    if (!strstr(errbuf, loc) || !strstr(errbuf, what))
        fail_msg("expected '%s%s' in the message, got: %s", loc, what, errbuf);
    /* one message only */
    const char *first = strstr(errbuf, "error:");
    if (!first || strstr(first + 1, "error:")) fail_msg("expected one error line, got: %s", errbuf);
}

#define BASE2 "[domain]\ndim = 2\ndx = 0.05\n[run]\nt_end = 1\n" /* 5 lines */

/* ---------------------------------------------------------------- defaults and keys */

/* what the [numerics] section of cs must hold */
typedef struct {
    int kernel, integrator;
    double cfl, cv, alpha, theta_p, theta_u, delta, rho_min, rho_max, dt_min;
} numerics_want;

/* Fails the test unless every [numerics] value of cs is the one in w, exactly. */
static void expect_numerics(numerics_want w) {
    assert_int_equal(cs.kernel, w.kernel);
    assert_int_equal(cs.integrator, w.integrator);
    const struct {
        const char *name;
        double got, want;
    } v[] = {{"cfl", cs.cfl, w.cfl},         {"cv", cs.cv, w.cv},
             {"alpha", cs.alpha, w.alpha},   {"theta_p", cs.theta_p, w.theta_p},
             {"theta_u", cs.theta_u, w.theta_u}, {"delta", cs.delta, w.delta},
             {"rho_min", cs.rho_min, w.rho_min}, {"rho_max", cs.rho_max, w.rho_max},
             {"dt_min", cs.dt_min, w.dt_min}};
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++)
        if (!(v[i].got == v[i].want)) fail_msg("%s = %.17g, expected %.17g", v[i].name, v[i].got, v[i].want);
}

static void test_defaults(void **state) {
    (void)state;
    case_defaults(&cs);
    assert_int_equal(cs.dim, 0);
    assert_near(cs.h_over_dx, 1.3, 0);
    assert_near(cs.rho0, 1000, 0);
    assert_near(cs.nu, 0, 0);
    assert_near(cs.c0, 0, 0);
    assert_int_equal(cs.eos, CASE_EOS_LINEAR);
    expect_numerics((numerics_want){.kernel = KERN_CUBIC, .integrator = CASE_INT_LEAPFROG,
                                    .cfl = 0.2, .cv = 0.05, .alpha = 0.02, .theta_p = 0.2,
                                    .theta_u = 0.2, .delta = 0, .rho_min = 0.8, .rho_max = 1.2,
                                    .dt_min = 1e-9});
    assert_int_equal(cs.nwalls, 0);
    assert_int_equal(cs.nblocks, 0);
    assert_int_equal(cs.has_box, 0);
    for (int a = 0; a < 3; a++) assert_int_equal(cs.periodic[a], 0);
    case_set_dim(&cs, 2);
    assert_near(cs.gravity[1], -9.81, 0);
    case_set_dim(&cs, 3);
    assert_near(cs.gravity[1], 0, 0);
    assert_near(cs.gravity[2], -9.81, 0);
}

static void test_minimal_derived_defaults(void **state) {
    (void)state;
    load_ok(BASE2 "[wall:tank]\nbox = 0 0 4 2\n[block:w]\nbox = 0 0 1 1\n");
    assert_int_equal(cs.dim, 2);
    assert_near(cs.dx, 0.05, 0);
    assert_near(cs.gravity[0], 0, 0);
    assert_near(cs.gravity[1], -9.81, 0);
    assert_near(cs.output_interval, 1.0 / 20, 1e-15);
    assert_near(cs.checkpoint_interval, 1.0 / 20, 1e-15);
    assert_int_equal(cs.nwalls, 1);
    assert_int_equal(cs.walls[0].shape, CASE_WALL_BOX);
    assert_int_equal(cs.walls[0].open, CASE_OPEN_YMAX);
    assert_int_equal(cs.walls[0].slip, CASE_SLIP_FREE);
    assert_int_equal(cs.walls[0].line, 6);
    assert_string_equal(cs.walls[0].name, "tank");
    assert_int_equal(cs.nblocks, 1);
    assert_near(cs.blocks[0].level, 1, 0);
    assert_int_equal(cs.blocks[0].line, 8);
    assert_true(strstr(cs.path, "case.ini") != NULL);

    load_ok("[domain]\ndim = 3\ndx = 0.1\n[run]\nt_end = 2\noutput_interval = 0.5\n"
            "[wall:t]\nbox = 0 0 0 1 1 1\n");
    assert_near(cs.gravity[2], -9.81, 0);
    assert_near(cs.gravity[1], 0, 0);
    assert_near(cs.checkpoint_interval, 0.5, 0);
    assert_int_equal(cs.snapshot_deflate, 0);
    assert_int_equal(cs.walls[0].open, CASE_OPEN_ZMAX);
}

static void test_every_key_2d(void **state) {
    (void)state;
    const char *text =
        "; every key, 2D\n"
        "[domain]\n"
        "dim = 2\n"
        "dx = 0.05 ; inline comment\n"
        "h_over_dx = 2\n"
        "periodic_x = -1 16\n"
        "box = -1 -0.5 16 4\n"
        "[fluid]\n"
        "rho0 = 998\n"
        "nu = 1e-6\n"
        "c0 = 40\n"
        "eos = tait\n"
        "gravity = 0.5, -9.8\n"
        "body_force = 1 0\n"
        "[numerics]\n"
        "kernel = wendland\n"
        "integrator = heun\n"
        "cfl = 0.3\n"
        "cv = 0.1\n"
        "alpha = 0.05\n"
        "theta_p = 0.5\n"
        "theta_u = 1\n"
        "delta = 0.1\n"
        "rho_min = 0.5\n"
        "rho_max = 1.5\n"
        "dt_min = 1e-8\n"
        "[run]\n"
        "t_end = 3\n"
        "output_interval = 0.1\n"
        "checkpoint_interval = 1\n"
        "snapshot_deflate = 4\n"
        "[wall:bed]\n"
        "polyline = 0 2  0 0  15 0\n"
        "           15 2\n" /* continuation */
        "slip = no\n"
        "velocity = 1 0\n"
        "[wall:lid]\n"
        "  box = 0 0 15 3\n" /* indented keys are keys */
        "  open = xmin, ymin\n"
        "[block:column]\n"
        "box = 0 0 1 2\n"
        "level = 1.5\n"
        "velocity = 0.5 -0.25\n";
    load_ok(text);
    assert_int_equal(cs.dim, 2);
    assert_near(cs.dx, 0.05, 0);
    assert_near(cs.h_over_dx, 2, 0);
    assert_int_equal(cs.periodic[0], 1);
    assert_int_equal(cs.periodic[1], 0);
    assert_near(cs.periodic_lo[0], -1, 0);
    assert_near(cs.periodic_hi[0], 16, 0);
    assert_int_equal(cs.has_box, 1);
    assert_near(cs.box_lo[0], -1, 0);
    assert_near(cs.box_lo[1], -0.5, 0);
    assert_near(cs.box_hi[0], 16, 0);
    assert_near(cs.box_hi[1], 4, 0);
    assert_near(cs.rho0, 998, 0);
    assert_near(cs.nu, 1e-6, 0);
    assert_near(cs.c0, 40, 0);
    assert_int_equal(cs.eos, CASE_EOS_TAIT);
    assert_near(cs.gravity[0], 0.5, 0);
    assert_near(cs.gravity[1], -9.8, 0);
    assert_near(cs.gravity[2], 0, 0);
    assert_near(cs.body_force[0], 1, 0);
    expect_numerics((numerics_want){.kernel = KERN_WENDLAND, .integrator = CASE_INT_HEUN,
                                    .cfl = 0.3, .cv = 0.1, .alpha = 0.05, .theta_p = 0.5,
                                    .theta_u = 1, .delta = 0.1, .rho_min = 0.5, .rho_max = 1.5,
                                    .dt_min = 1e-8});
    assert_near(cs.t_end, 3, 0);
    assert_near(cs.output_interval, 0.1, 0);
    assert_near(cs.checkpoint_interval, 1, 0);
    assert_int_equal(cs.snapshot_deflate, 4);
    assert_int_equal(cs.nwalls, 2);
    const case_wall *w = &cs.walls[0];
    assert_string_equal(w->name, "bed");
    assert_int_equal(w->line, 32);
    assert_int_equal(w->shape, CASE_WALL_POLYLINE);
    assert_int_equal(w->ncoords, 8);
    static const double pts[8] = {0, 2, 0, 0, 15, 0, 15, 2};
    for (int i = 0; i < 8; i++) assert_near(w->coords[i], pts[i], 0);
    assert_int_equal(w->slip, CASE_SLIP_NO);
    assert_near(w->velocity[0], 1, 0);
    assert_int_equal(w->open, 0);
    w = &cs.walls[1];
    assert_int_equal(w->shape, CASE_WALL_BOX);
    assert_near(w->box_hi[0], 15, 0);
    assert_near(w->box_hi[1], 3, 0);
    assert_int_equal(w->open, CASE_OPEN_XMIN | CASE_OPEN_YMIN);
    const case_block *b = &cs.blocks[0];
    assert_string_equal(b->name, "column");
    assert_near(b->hi[1], 2, 0);
    assert_near(b->level, 1.5, 0);
    assert_near(b->velocity[0], 0.5, 0);
    assert_near(b->velocity[1], -0.25, 0);
}

static void test_every_key_3d(void **state) {
    (void)state;
    const char *text = "[run]\n" /* dim after other keys */
                       "t_end = 1\n"
                       "[fluid]\n"
                       "c0 = auto\n"
                       "eos = linear\n"
                       "gravity = 0 0 -9.81\n"
                       "body_force = 0 0.1 0\n"
                       "[numerics]\n"
                       "kernel = cubic\n"
                       "integrator = euler\n"
                       "[domain]\n"
                       "periodic_y = 0 2\n"
                       "periodic_z = -1 5\n"
                       "dim = 3\n"
                       "dx = 0.1\n"
                       "[wall:tank]\n"
                       "box = 0 0 0 2 1 1\n"
                       "open = top xmax\n"
                       "velocity = 0 0 0.5\n"
                       "[wall:ramp]\n"
                       "face = 0 0 0  1 0 0\n"
                       "       1 1 0  0 1 0\n"
                       "[block:w]\n"
                       "box = 0 0 0 0.5 1 0.5\n";
    load_ok(text);
    assert_int_equal(cs.dim, 3);
    assert_near(cs.c0, 0, 0);
    assert_int_equal(cs.integrator, CASE_INT_EULER);
    assert_int_equal(cs.periodic[1], 1);
    assert_int_equal(cs.periodic[2], 1);
    assert_near(cs.periodic_lo[2], -1, 0);
    assert_near(cs.body_force[1], 0.1, 0);
    assert_int_equal(cs.walls[0].open, CASE_OPEN_ZMAX | CASE_OPEN_XMAX);
    assert_near(cs.walls[0].velocity[2], 0.5, 0);
    assert_near(cs.walls[0].box_hi[0], 2, 0);
    assert_near(cs.walls[0].box_hi[2], 1, 0);
    assert_int_equal(cs.walls[1].shape, CASE_WALL_FACE);
    assert_int_equal(cs.walls[1].ncoords, 12);
    assert_int_equal(cs.walls[1].open, 0);
    assert_near(cs.blocks[0].level, 0.5, 0);
    assert_near(cs.blocks[0].hi[2], 0.5, 0);

    /* open = none, CRLF line ends, a BOM, ':' separator */
    load_ok("\xEF\xBB\xBF[domain]\r\ndim: 2\r\ndx = 0.1\r\n[run]\r\nt_end = 1\r\n"
            "[wall:t]\r\nbox = 0 0 1 1\r\nopen = none\r\n");
    assert_int_equal(cs.walls[0].open, 0);
}

/* ---------------------------------------------------------------- errors */

static void test_error_malformed(void **state) {
    (void)state;
    expect_error(BASE2 "[fluid]\nthis is not a key\n", 7, "malformed line 'this is not a key'");
    expect_error("[domain\ndim = 2\n", 1, "malformed section header");
    expect_error(BASE2 "[fluid] rho0 = 3\n", 6, "malformed section header");
    /* the earliest error wins: malformed line 2 before an unknown key at line 7 */
    expect_error("[domain]\nbroken\ndim = 2\ndx = 0.05\n[run]\nt_end = 1\nfoo = 1\n", 2,
                 "malformed line");
    expect_error("dim = 2\n", 1, "key 'dim' before any [section]");
}

static void test_error_unknown(void **state) {
    (void)state;
    expect_error("[domain]\ndim = 2\n[fluid]\nfoo = 1\n", 4, "unknown key 'foo' in [fluid]");
    expect_error(BASE2 "[wall:t]\nbox = 0 0 1 1\nheight = 3\n", 8, "unknown key 'height' in [wall:t]");
    expect_error(BASE2 "[block:b]\nbox = 0 0 1 1\nlevle = 3\n", 8, "unknown key 'levle' in [block:b]");
    expect_error(BASE2 "\n\n\n[walls]\n", 9, "unknown section [walls]");
    expect_error(BASE2 "[wall]\nbox = 0 0 1 1\n", 6, "section [wall] needs a name");
    expect_error(BASE2 "[wall:a]\nbox = 0 0 1 1\n[wall:a]\n", 8, "duplicate section [wall:a] (first on line 6)");
    expect_error(BASE2 "[domain]\n", 6, "duplicate section [domain] (first on line 1)");
    expect_error(BASE2 "[fluid]\nrho0 = 1\nrho0 = 2\n", 8, "[fluid] rho0: set twice (first on line 7)");
    /* every section's unknown-key message lists its keys */
    expect_error("[domain]\ndim = 2\n[fluid]\nfoo = 1\n", 4,
                 "in [fluid] (known: rho0, nu, c0, eos, gravity, body_force, wall_drag, manning)");
    expect_error(BASE2 "[block:b]\nheight = 3\n", 7, "in [block:b] (known: box, level, velocity)");
    expect_error(BASE2 "[wall:a]\nbox = 0 0 1 1\n[wall:b]\nbox = 0 0 1 1\n[wall:a]\n", 10,
                 "duplicate section [wall:a] (first on line 6)");
}

static void test_error_missing(void **state) {
    (void)state;
    expect_error("[domain]\ndim = 2\ndx = 0.1\n", 0, "missing required key [run] t_end");
    expect_error("[domain]\ndim = 2\n[run]\nt_end = 1\n", 0, "missing required key [domain] dx");
    expect_error("[domain]\ndx = 1\n[run]\nt_end = 1\n", 0, "missing required key [domain] dim");
    expect_error(BASE2 "[wall:t]\nslip = no\n", 6, "[wall:t] needs a shape");
    expect_error(BASE2 "[block:b]\nlevel = 1\n", 6, "[block:b] needs box");
    expect_error(BASE2 "[fluid]\nrho0 =\n", 7, "[fluid] rho0: missing value");
    expect_error(BASE2 "snapshot_deflate = 2.5\n", 6, "[run] snapshot_deflate: must be an integer, got 2.5");
    expect_error(BASE2 "snapshot_deflate = 10\n", 6, "[run] snapshot_deflate: must be in [0, 9], got 10");

    int rc = case_load("/nonexistent/dir/case.ini", &cs);
    assert_int_equal(rc, -1);
}

/* out-of-range and wrong-type values, one key at a time */
static void test_error_ranges(void **state) {
    (void)state;
    static const struct {
        const char *sec, *line, *msg;
    } bad[] = {
        {"domain", "dx = -1", "[domain] dx: must be > 0, got -1"},
        {"domain", "dx = 0", "[domain] dx: must be > 0, got 0"},
        {"domain", "dim = 4", "[domain] dim: must be 2 or 3, got '4'"},
        {"domain", "dim = 2.0", "[domain] dim: must be 2 or 3"},
        {"domain", "h_over_dx = 0.5", "[domain] h_over_dx: must be in [1, 3], got 0.5"},
        {"domain", "h_over_dx = 3.5", "[domain] h_over_dx: must be in [1, 3]"},
        {"domain", "periodic_x = 2 1", "[domain] periodic_x: hi must be > lo"},
        {"domain", "periodic_x = 2", "[domain] periodic_x: expected 2 numbers"},
        {"fluid", "rho0 = 0", "[fluid] rho0: must be > 0, got 0"},
        {"fluid", "nu = -1e-6", "[fluid] nu: must be >= 0"},
        {"fluid", "c0 = -3", "[fluid] c0: must be >= 0, got -3"},
        {"fluid", "c0 = fast", "[fluid] c0: expected a number or 'auto', got 'fast'"},
        {"fluid", "eos = ideal", "[fluid] eos: expected 'linear' or 'tait', got 'ideal'"},
        {"fluid", "gravity = 0 -9.81 x", "[fluid] gravity: expected numbers, got 'x'"},
        {"numerics", "kernel = gauss", "[numerics] kernel: expected 'cubic' or 'wendland'"},
        {"numerics", "integrator = rk4", "[numerics] integrator: expected 'leapfrog', 'euler' or 'heun'"},
        {"numerics", "cfl = 0", "[numerics] cfl: must be in (0, 2], got 0"},
        {"numerics", "cfl = 2.5", "[numerics] cfl: must be in (0, 2], got 2.5"},
        {"numerics", "cv = 0", "[numerics] cv: must be in (0, 1]"},
        {"numerics", "cv = 1.1", "[numerics] cv: must be in (0, 1]"},
        {"numerics", "alpha = -0.1", "[numerics] alpha: must be >= 0"},
        {"numerics", "theta_p = 1.1", "[numerics] theta_p: must be in [0, 1]"},
        {"numerics", "theta_u = -0.1", "[numerics] theta_u: must be in [0, 1]"},
        {"numerics", "delta = 2", "[numerics] delta: must be in [0, 1]"},
        {"numerics", "rho_min = 0", "[numerics] rho_min: must be in (0, 1)"},
        {"numerics", "rho_min = 1", "[numerics] rho_min: must be in (0, 1)"},
        {"numerics", "rho_max = 1", "[numerics] rho_max: must be > 1"},
        {"numerics", "dt_min = 0", "[numerics] dt_min: must be > 0"},
        {"numerics", "cfl = 0.2x", "[numerics] cfl: expected a number, got '0.2x'"},
        {"numerics", "cfl = 0.2 0.3", "[numerics] cfl: expected a number, got '0.2 0.3'"},
        {"numerics", "cfl = nan", "[numerics] cfl: expected a number, got 'nan'"},
        {"run", "t_end = -1", "[run] t_end: must be > 0, got -1"},
        {"run", "output_interval = 0", "[run] output_interval: must be > 0"},
        {"run", "checkpoint_interval = -2", "[run] checkpoint_interval: must be > 0"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char text[512];
        int n = 0, line = 0, lno = 0;
        const char *secs[] = {"domain", "fluid", "numerics", "run"};
        for (int s = 0; s < 4; s++) {
            n += snprintf(text + n, sizeof text - n, "[%s]\n", secs[s]);
            lno++;
            const char *base = s == 0 ? "dim = 2\ndx = 0.05\n" : s == 3 ? "t_end = 1\n" : "";
            /* leave out the base key being tested */
            char key[32];
            sscanf(bad[i].line, "%31s", key);
            const char *p = base;
            while (*p) {
                const char *e = strchr(p, '\n');
                if (strncmp(p, key, strlen(key)) != 0 || p[strlen(key)] != ' ') {
                    n += snprintf(text + n, sizeof text - n, "%.*s\n", (int)(e - p), p);
                    lno++;
                }
                p = e + 1;
            }
            if (strcmp(secs[s], bad[i].sec) == 0) {
                n += snprintf(text + n, sizeof text - n, "%s\n", bad[i].line);
                line = ++lno;
            }
        }
        expect_error(text, line, bad[i].msg);
    }
}

static void test_error_dim_dependent(void **state) {
    (void)state;
    expect_error(BASE2 "[fluid]\ngravity = 0 0 -9.81\n", 7,
                 "[fluid] gravity: expected 2 numbers (x y) in 2D, got 3");
    expect_error("[fluid]\nbody_force = 1 0\n[domain]\ndim = 3\ndx = 1\n[run]\nt_end = 1\n", 2,
                 "[fluid] body_force: expected 3 numbers (x y z) in 3D, got 2");
    expect_error(BASE2 "[domain]\n", 6, "duplicate section");
    expect_error("[domain]\ndim = 2\ndx = 0.05\nperiodic_z = 0 1\n[run]\nt_end = 1\n", 4,
                 "[domain] periodic_z: only in 3D");
    expect_error("[domain]\ndim = 2\ndx = 0.05\nbox = 0 0 1\n[run]\nt_end = 1\n", 4,
                 "[domain] box: expected 4 numbers");
    expect_error(BASE2 "[wall:t]\nbox = 0 0 0 1 1 1\n", 7,
                 "[wall:t] box: expected 4 numbers (x0 y0 x1 y1) in 2D, got 6");
    expect_error(BASE2 "[wall:t]\nbox = 0 1 1 1\n", 7, "[wall:t] box: y1 must be > y0");
    expect_error(BASE2 "[block:b]\nbox = 2 0 1 1\n", 7, "[block:b] box: x1 must be > x0");
    expect_error(BASE2 "[wall:t]\npolyline = 0 0\n", 7, "[wall:t] polyline: needs at least 2 points, got 1");
    expect_error(BASE2 "[wall:t]\npolyline = 0 0 1\n", 7, "[wall:t] polyline: expected x y pairs");
    expect_error(BASE2 "[wall:t]\nface = 0 0 0 1 0 0 0 1 0\n", 7,
                 "[wall:t] face: only in 3D (dim = 2; use polyline or box)");
    expect_error("[domain]\ndim = 3\ndx = 0.1\n[run]\nt_end = 1\n[wall:t]\npolyline = 0 0 1 1\n", 7,
                 "[wall:t] polyline: only in 2D");
    expect_error("[domain]\ndim = 3\ndx = 0.1\n[run]\nt_end = 1\n[wall:t]\nface = 0 0 0 1 0 0\n", 7,
                 "[wall:t] face: expected 3 or 4 vertices");
    expect_error("[domain]\ndim = 3\ndx = 0.1\n[run]\nt_end = 1\n[wall:t]\n"
                 "face = 0 0 0 1 0 0 1 1 0 0 1 0 0 0 1\n",
                 7, "[wall:t] face: expected 3 or 4 vertices");
    expect_error(BASE2 "[wall:t]\nbox = 0 0 1 1\nopen = zmax\n", 8, "[wall:t] open: zmin/zmax only in 3D");
    expect_error(BASE2 "[wall:t]\nbox = 0 0 1 1\nopen = roof\n", 8, "[wall:t] open: unknown side 'roof'");
    expect_error(BASE2 "[wall:t]\nbox = 0 0 1 1\nopen = none top\n", 8, "'none' cannot be combined");
    expect_error(BASE2 "[wall:t]\npolyline = 0 0 1 0\nopen = top\n", 8, "[wall:t] open: only for box walls");
    expect_error(BASE2 "[wall:t]\nbox = 0 0 1 1\npolyline = 0 0 1 0\n", 8,
                 "[wall:t] polyline: a wall has one shape, but box is set on line 7");
    expect_error(BASE2 "[wall:t]\nbox = 0 0 1 1\nslip = yes\n", 8, "[wall:t] slip: expected 'free' or 'no'");
    expect_error(BASE2 "[wall:t]\nbox = 0 0 1 1\nvelocity = 1 2 3\n", 8,
                 "[wall:t] velocity: expected 2 numbers");
    expect_error(BASE2 "[block:b]\nbox = 0 0 1 1\nvelocity = 1\n", 8, "[block:b] velocity: expected 2 numbers");
    expect_error(BASE2 "[block:b]\nbox = 0 0 1 1\nlevel = high\n", 8, "[block:b] level: expected a number");
}

static void test_continuation_and_long_lines(void **state) {
    (void)state;
    /* a continuation of a non-list key is an error */
    expect_error(BASE2 "[fluid]\ngravity = 0\n  -9.81\n", 8,
                 "[fluid] gravity: indented line continues the value of 'gravity'");
    /* comments on continuation lines; indented keys and section headers after keys */
    load_ok(BASE2 "[wall:t]\npolyline = 0 2 0 0 ; left\n   4 0 ; floor\n   4 2\n"
            "  slip = no\n  [block:b]\n  box = 0 0 1 1\n");
    assert_int_equal(cs.walls[0].ncoords, 8);
    assert_int_equal(cs.walls[0].slip, CASE_SLIP_NO);
    assert_int_equal(cs.nblocks, 1);
    assert_int_equal(cs.blocks[0].line, 11);
    /* a polyline over many continuation lines */
    char text[8192];
    int n = snprintf(text, sizeof text, BASE2 "[wall:bed]\npolyline = 0 0\n");
    for (int i = 1; i <= 100; i++) n += snprintf(text + n, sizeof text - n, "   %d %d\n", i, i % 2);
    load_ok(text);
    assert_int_equal(cs.walls[0].ncoords, 202);
    assert_near(cs.walls[0].coords[200], 100, 0);
    /* past CASE_MAX_COORDS */
    n = snprintf(text, sizeof text, BASE2 "[wall:bed]\npolyline = 0 0\n");
    for (int i = 1; i <= 130; i++) n += snprintf(text + n, sizeof text - n, "   %d %d\n", i, i % 2);
    expect_error(text, 7 + 128, "[wall:bed] polyline: too many numbers");
    /* an overlong line is an error, not silently split */
    n = snprintf(text, sizeof text, BASE2 "[wall:bed]\npolyline =");
    for (int i = 0; i < 60; i++) n += snprintf(text + n, sizeof text - n, " %d.5 0", i);
    snprintf(text + n, sizeof text - n, "\n");
    expect_error(text, 7, "line too long");
}

/* ---------------------------------------------------------------- sound speed */

#define BASE3 "[domain]\ndim = 3\ndx = 10\n[run]\nt_end = 1\n" /* 5 lines */

/* the georeferenced sections: every key, paths relative to the case file, defaults */
static void test_geo_sections(void **state) {
    (void)state;
    load_ok(BASE3 "[terrain]\ndem = dem.tif\n");
    char want[256];
    snprintf(want, sizeof want, "%s/dem.tif", tmpdir);
    assert_string_equal(cs.terrain.dem, want);
    assert_string_equal(cs.terrain.crs, "auto");
    assert_string_equal(cs.terrain.manning_map, "");
    assert_string_equal(cs.terrain.manning_attribute, "manning");
    assert_near(cs.terrain.fill_distance, 4, 0);
    assert_int_equal(cs.terrain.resample, CASE_RESAMPLE_AUTO);
    assert_int_equal(cs.outflow, 1); /* default on with a terrain */
    assert_int_equal(cs.perimeter.nodata_walls, 1);
    assert_near(cs.perimeter.wall_height, 100, 0); /* 10 dx */
    /* a terrain study's numerics: SPHERA's field-scale set, named for the log */
    assert_near(cs.cfl, 0.25, 0);
    assert_near(cs.alpha, 0.1, 0);
    assert_near(cs.theta_p, 0.25, 0);
    assert_near(cs.theta_u, 0, 0);
    assert_near(cs.boundary_refresh, 0.1, 0);
    assert_string_equal(cs.numerics_note,
                        "cfl 0.25, alpha 0.1, theta_p 0.25, theta_u 0, boundary_refresh 0.1, "
                        "wall_reaction 0");
    /* a key given wins, and is not named */
    load_ok(BASE3 "[numerics]\ncfl = 0.1\ntheta_u = 0.3\n[terrain]\ndem = dem.tif\n");
    assert_near(cs.cfl, 0.1, 0);
    assert_near(cs.theta_u, 0.3, 0);
    assert_near(cs.alpha, 0.1, 0);
    assert_string_equal(cs.numerics_note, "alpha 0.1, theta_p 0.25, boundary_refresh 0.1, wall_reaction 0");

    load_ok("[domain]\ndim = 3\ndx = 10\noutflow = no\n[run]\nt_end = 1\n[terrain]\ndem = /d/x.asc\ncrs = EPSG:32632\n"
            "clip = 1 2 3 4\ncell = 20\nresample = average\nfill_distance = 0\n"
            "study_area = a.gpkg\norigin = 5 6 7\nmanning_map = n/land.gpkg\n"
            "manning_attribute = n_2020\n"
            "[perimeter]\nsimplify = 0.1\nnodata = outflow\nwall_height = 5\nslip = no\n"
            "[water:lake]\npolygons = w/lake.geojson\nlevel_attribute = level_m\n"
            "level = 100\nmode = flat_lake\nlake_eps = 0.2\nbathymetry = thalweg\n"
            "thalweg = 1 2 3 4\nvolume = 5e6\n"
            "[region:dig]\npolygons = r.shp\nz = -3\n"
            "[dam:d]\npolygons = dam.geojson\nwidth = 12\n"
            "[structure:wall]\nmesh = m.ply\nposition = 500000 5000000 10\n"
            "rotation = 90\nscale = 2\nslip = no\n");
    assert_int_equal(cs.outflow, 0);
    assert_string_equal(cs.terrain.dem, "/d/x.asc");
    assert_string_equal(cs.terrain.crs, "EPSG:32632");
    assert_true(cs.terrain.has_clip && cs.terrain.clip[3] == 4);
    assert_near(cs.terrain.cell, 20, 0);
    assert_int_equal(cs.terrain.resample, CASE_RESAMPLE_AVERAGE);
    assert_near(cs.terrain.fill_distance, 0, 0);
    assert_true(cs.terrain.has_origin && cs.terrain.origin[2] == 7);
    snprintf(want, sizeof want, "%s/n/land.gpkg", tmpdir);
    assert_string_equal(cs.terrain.manning_map, want);
    assert_string_equal(cs.terrain.manning_attribute, "n_2020");
    assert_near(cs.perimeter.simplify, 0.1, 0);
    assert_int_equal(cs.perimeter.nodata_walls, 0);
    assert_near(cs.perimeter.wall_height, 5, 0);
    assert_int_equal(cs.perimeter.slip, CASE_SLIP_NO);
    assert_int_equal(cs.nwater, 1);
    assert_string_equal(cs.water[0].name, "lake");
    snprintf(want, sizeof want, "%s/w/lake.geojson", tmpdir);
    assert_string_equal(cs.water[0].polygons, want);
    assert_string_equal(cs.water[0].level_attribute, "level_m");
    assert_true(cs.water[0].has_level && cs.water[0].level == 100);
    assert_int_equal(cs.water[0].mode, CASE_WATER_FLAT_LAKE);
    assert_near(cs.water[0].lake_eps, 0.2, 0);
    assert_int_equal(cs.water[0].bathymetry, CASE_BATHY_THALWEG);
    assert_true(cs.water[0].has_thalweg && cs.water[0].thalweg[2] == 3);
    assert_near(cs.water[0].volume, 5e6, 0);
    assert_int_equal(cs.nregions, 1);
    assert_near(cs.regions[0].z, -3, 0);
    assert_int_equal(cs.ndams, 1);
    assert_near(cs.dams[0].width, 12, 0);
    assert_int_equal(cs.nstructures, 1);
    assert_near(cs.structures[0].position[1], 5e6, 0);
    assert_near(cs.structures[0].rotation, 90, 0);
    assert_near(cs.structures[0].scale, 2, 0);
    assert_int_equal(cs.structures[0].slip, CASE_SLIP_NO);

    /* flood outputs and damage */
    load_ok(BASE3 "[terrain]\ndem = d.tif\n[outputs]\ngrid_cell = 20\n"
            "grid_interval = 5\nthreshold = 0.1\nspray_filter = yes\nmin_particles = 3\n"
            "monitor_interval = 0.5\npoints = p.geojson\nlines = l.geojson\n"
            "[section:bridge]\nlines = s.geojson\n"
            "[damage]\nsubstations = sub.gpkg\ntype_attribute = kind\n"
            "value_hv = 50000\nvalue_mv = 20000\nvalue_lv = 10000\ncurrency = USD\n"
            "pos_full = 0.5\npos_slope = 2\neos_threshold = 0.4\nrestoration_h = 12\n"
            "buildings = b.shp\nclass_attribute = use\ncurves = c.csv\n");
    assert_near(cs.outputs.grid_cell, 20, 0);
    assert_near(cs.outputs.grid_interval, 5, 0);
    assert_near(cs.outputs.threshold, 0.1, 0);
    assert_int_equal(cs.outputs.spray_filter, 1);
    assert_near(cs.outputs.min_particles, 3, 0);
    assert_near(cs.outputs.monitor_interval, 0.5, 0);
    assert_true(strstr(cs.outputs.points, "/p.geojson") != NULL);
    assert_int_equal(cs.nsections, 1);
    assert_string_equal(cs.sections[0].name, "bridge");
    assert_string_equal(cs.damage.type_attribute, "kind");
    assert_near(cs.damage.value[0], 50000, 0);
    assert_near(cs.damage.value[2], 10000, 0);
    assert_string_equal(cs.damage.currency, "USD");
    assert_near(cs.damage.restoration_h, 12, 0);
    assert_string_equal(cs.damage.class_attribute, "use");
    /* defaults */
    load_ok(BASE3 "[terrain]\ndem = d.tif\n");
    assert_near(cs.outputs.threshold, 0.05, 0);
    assert_near(cs.outputs.min_particles, 1, 0);
    assert_near(cs.outputs.grid_interval, cs.output_interval, 0);
    assert_near(cs.damage.value[1], 16400, 0);
    assert_near(cs.damage.pos_full, 0.52, 0);
    assert_near(cs.damage.pos_slope, 1.92, 0);
    assert_near(cs.damage.eos_threshold, 0.49, 0);
    assert_near(cs.damage.restoration_h, 11, 0);
    assert_string_equal(cs.damage.type_attribute, "type");

    /* a lab case has no terrain and no outflow */
    load_ok(BASE2);
    assert_int_equal(cs.terrain.line, 0);
    assert_int_equal(cs.outflow, 0);
}

static void test_geo_errors(void **state) {
    (void)state;
    expect_error(BASE3 "[terrain]\ncell = 1\n", 6, "[terrain] needs dem");
    expect_error(BASE3 "[terrain]\ndem = a\nfoo = 1\n", 8, "unknown key 'foo' in [terrain]");
    expect_error(BASE3 "[terrain]\ndem = a\nclip = 1 2 3\n", 8, "[terrain] clip: expected 4 numbers");
    expect_error(BASE3 "[terrain]\ndem = a\nclip = 3 2 1 4\n", 6, "clip: expected xmin ymin xmax ymax");
    expect_error(BASE3 "[terrain]\ndem = a\nresample = spline\n", 8, "[terrain] resample: expected");
    expect_error(BASE3 "[terrain]\ndem = a\ncell = -1\n", 8, "[terrain] cell: must be >= 0");
    expect_error(BASE3 "[terrain]\ndem = a\n[terrain]\n", 8, "duplicate section [terrain]");
    expect_error(BASE3 "[terrain:x]\n", 6, "[terrain] takes no name");
    expect_error(BASE2 "[terrain]\ndem = a\n", 6, "a terrain study is 3D");
    expect_error(BASE3 "[water:w]\npolygons = p.geojson\n", 6, "needs a [terrain] section");
    expect_error(BASE3 "[terrain]\ndem = a\n[water:w]\nlevel = 3\n", 8, "[water:w] needs polygons");
    expect_error(BASE3 "[terrain]\ndem = a\n[water:w]\npolygons = p\nbathymetry = thalweg\n", 8,
                 "bathymetry = thalweg needs thalweg");
    expect_error(BASE3 "[terrain]\ndem = a\n[water:w]\npolygons = p\n[water:w]\n", 10,
                 "duplicate section [water:w] (first on line 8)");
    expect_error(BASE3 "[terrain]\ndem = a\n[water]\n", 8, "section [water] needs a name");
    expect_error(BASE3 "[terrain]\ndem = a\n[region:r]\npolygons = p\n", 8, "[region:r] needs z");
    expect_error(BASE3 "[terrain]\ndem = a\n[structure:s]\nmesh = m\nscale = 0\n", 10,
                 "[structure:s] scale: must be > 0");
    expect_error(BASE3 "[terrain]\ndem = a\n[perimeter]\nnodata = maybe\n", 9,
                 "[perimeter] nodata: expected 'outflow' or 'wall'");
    expect_error("[domain]\ndim = 3\noutflow = perhaps\n", 3, "[domain] outflow: expected 'yes' or 'no'");
    expect_error(BASE3 "[outputs]\nthreshold = 0.1\n", 6, "this section needs a [terrain] section");
    expect_error(BASE3 "[terrain]\ndem = a\n[section:s]\n", 8, "[section:s] needs lines");
    expect_error(BASE3 "[terrain]\ndem = a\n[damage]\neos_threshold = 2\n", 9, "[damage] eos_threshold: must be in [0, 1]");
}

static void test_sound_speed(void **state) {
    (void)state;
    load_ok(BASE2 "[fluid]\nc0 = 33\n[block:b]\nbox = 0 0 1 2\n");
    assert_near(case_sound_speed(&cs), 33, 0);

    load_ok(BASE2 "[block:a]\nbox = 0 0 1 2\n[block:b]\nbox = 2 1 3 1.5\nlevel = 3\n");
    /* Hmax = max(2 - 0, 3 - 1) = 2 */
    assert_near(case_sound_speed(&cs), 10 * sqrt(2 * 9.81 * 2), 1e-12);

    load_ok(BASE2 "[fluid]\ngravity = 0 0\n[block:b]\nbox = 0 0 1 1\n"
            "velocity = 3 4\n");
    assert_near(case_sound_speed(&cs), 50, 1e-12);

    /* faster than free fall: 10 max|v| keeps the Mach number near 0.1 */
    load_ok(BASE2 "[block:b]\nbox = 0 0 1 0.1\nvelocity = 6 8\n");
    assert_near(case_sound_speed(&cs), 100, 1e-12);
    /* a moving lid without gravity (lid-driven cavity) */
    load_ok(BASE2 "[fluid]\ngravity = 0 0\n[wall:lid]\npolyline = 0 1 1 1\n"
            "velocity = 2 0\n[block:b]\nbox = 0 0 1 1\n");
    assert_near(case_sound_speed(&cs), 20, 1e-12);
    /* an inlet's water column (level - the section's bottom) and its speed count too */
    load_ok(BASE2 "[block:b]\nbox = 0 0 1 0.5\n[inlet:up]\n"
            "section = 0 0.25 0 2\nlevel = 1.25\nvelocity = 0.5\n");
    assert_near(case_sound_speed(&cs), 10 * sqrt(2 * 9.81 * 1), 1e-12);
    assert_int_equal(cs.ninlets, 1);
    assert_int_equal(cs.inlets[0].law, CASE_INLET_VELOCITY);
    load_ok(BASE2 "[block:b]\nbox = 0 0 1 0.1\n[inlet:up]\n"
            "section = 0 0 0 0.1\nvelocity = 30\n");
    assert_near(case_sound_speed(&cs), 300, 1e-12);

    /* no gravity, no flow: -1 with a message */
    load_ok(BASE2 "[fluid]\ngravity = 0 0\n[block:b]\nbox = 0 0 1 1\n");
    capture_begin();
    double c0 = case_sound_speed(&cs);
    capture_end();
    assert_true(c0 == -1);
    assert_non_null(strstr(errbuf, "case.ini: [fluid] c0: cannot be 'auto' without gravity or flow; set it"));
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_defaults),
        cmocka_unit_test(test_minimal_derived_defaults),
        cmocka_unit_test(test_every_key_2d),
        cmocka_unit_test(test_every_key_3d),
        cmocka_unit_test(test_error_malformed),
        cmocka_unit_test(test_error_unknown),
        cmocka_unit_test(test_error_missing),
        cmocka_unit_test(test_error_ranges),
        cmocka_unit_test(test_error_dim_dependent),
        cmocka_unit_test(test_geo_sections),
        cmocka_unit_test(test_geo_errors),
        cmocka_unit_test(test_continuation_and_long_lines),
        cmocka_unit_test(test_sound_speed),
    };
    return cmocka_run_group_tests(tests, group_setup, tmpdir_teardown);
}
