/* Shared fixtures of the unit tests (a header, not a test: run.sh and the Makefile build only
 * test_*.c): a temporary folder per test binary, paths in it, text files, stderr captured into
 * a buffer, and assert_near. Include after <cmocka.h>. */
#ifndef SPATE_TEST_UTIL_H
#define SPATE_TEST_UTIL_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* |a - b| <= tol, else the test fails naming a and both values (a NaN fails) */
#define assert_near(a, b, tol) \
    do { \
        double a_ = (a), b_ = (b); \
        if (!(fabs(a_ - b_) <= (tol))) fail_msg("%s = %.17g, expected %.17g", #a, a_, b_); \
    } while (0)

static char tmpdir[64];   /* the binary's temporary folder, made by tmpdir_make */
static char errbuf[8192]; /* what stderr got between capture_begin and capture_end */

/* Makes tmpdir, /tmp/spate_test_<tag>_XXXXXX; 0, or -1 when it cannot (a group setup's result). */
static inline int tmpdir_make(const char *tag) {
    snprintf(tmpdir, sizeof tmpdir, "/tmp/spate_test_%s_XXXXXX", tag);
    return mkdtemp(tmpdir) ? 0 : -1;
}

/* A group teardown: removes tmpdir and everything in it (kept when KEEP is set); 0, or -1. */
static inline int tmpdir_teardown(void **state) {
    (void)state;
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    return getenv("KEEP") || system(cmd) == 0 ? 0 : -1;
}

/* buf = tmpdir/name */
static inline void path_in(char *buf, size_t cap, const char *name) {
    snprintf(buf, cap, "%s/%s", tmpdir, name);
}

/* Writes text to the file path; the test fails if it cannot. */
static inline void write_text(const char *path, const char *text) {
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

/* stderr goes to tmpdir/err.txt from capture_begin until capture_end, which copies it into
 * errbuf (NUL-terminated, cut at its size). */
static int capture_saved = -1;
static FILE *capture_file;
static inline void capture_begin(void) {
    char ep[200];
    path_in(ep, sizeof ep, "err.txt");
    fflush(stderr);
    capture_saved = dup(2);
    capture_file = fopen(ep, "w+");
    assert_non_null(capture_file);
    dup2(fileno(capture_file), 2);
}
static inline void capture_end(void) {
    fflush(stderr);
    dup2(capture_saved, 2);
    close(capture_saved);
    rewind(capture_file);
    size_t n = fread(errbuf, 1, sizeof errbuf - 1, capture_file);
    errbuf[n] = 0;
    fclose(capture_file);
}

#ifdef SPATE_SCENE_H
/* Writes a scene file at path: a terrain of nx x ny cells with geotransform gt, elevations z
 * (row 0 north; NULL: all 0), a local origin, a test CRS, and no water; 0, or -1. */
static inline int write_test_scene(const char *path, size_t nx, size_t ny, const double gt[6],
                                   const double *z, const double origin[3]) {
    scene_t sc;
    memset(&sc, 0, sizeof sc);
    if (ter_alloc(&sc.t, nx, ny, gt)) return -1;
    for (size_t i = 0; i < nx * ny; i++) sc.t.z[i] = z ? z[i] : 0;
    sc.t.crs_wkt = strdup("LOCAL_CS[\"test\",UNIT[\"metre\",1]]");
    sc.t.source_crs_wkt = strdup(sc.t.crs_wkt);
    memcpy(sc.t.origin, origin, sizeof sc.t.origin);
    int rc = !sc.t.crs_wkt || !sc.t.source_crs_wkt || scene_alloc_layers(&sc) ||
                     scene_write_file(path, &sc, "")
                 ? -1
                 : 0;
    scene_free(&sc);
    return rc;
}
#endif

#endif
