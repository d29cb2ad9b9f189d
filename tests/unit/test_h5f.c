/* Unit tests for common/h5f.c, common/part.c and common/boundary.c: typed HDF5 files,
 * atomic writes, kind/version checks, validation on read and clear error messages. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <dirent.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "boundary.h"
#include "h5f.h"
#include "log.h"
#include "part.h"

/* ---- fixtures: a fresh temporary directory per test ---- */

typedef struct {
    char dir[64];
    char buf[1100];
} fixture;

static int setup(void **state) {
    fixture *fx = calloc(1, sizeof *fx);
    if (!fx) return -1;
    strcpy(fx->dir, "/tmp/spate_test_h5f_XXXXXX");
    if (!mkdtemp(fx->dir)) {
        free(fx);
        return -1;
    }
    *state = fx;
    return 0;
}

static int teardown(void **state) {
    fixture *fx = *state;
    DIR *d = opendir(fx->dir);
    if (d) {
        struct dirent *e;
        char p[1200];
        while ((e = readdir(d))) {
            if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
            snprintf(p, sizeof p, "%s/%s", fx->dir, e->d_name);
            unlink(p);
        }
        closedir(d);
    }
    rmdir(fx->dir);
    free(fx);
    return 0;
}

static const char *path_in(void **state, const char *name) {
    fixture *fx = *state;
    snprintf(fx->buf, sizeof fx->buf, "%s/%s", fx->dir, name);
    return fx->buf;
}

static int file_exists(const char *p) {
    struct stat st;
    return stat(p, &st) == 0;
}

static void write_text(const char *p, const char *text) {
    FILE *f = fopen(p, "wb");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

/* reads a whole file into a malloc'ed buffer */
static char *slurp(const char *p, size_t *len) {
    FILE *f = fopen(p, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *b = malloc((size_t)n + 1);
    size_t k = fread(b, 1, (size_t)n, f);
    fclose(f);
    b[k] = '\0';
    *len = k;
    return b;
}

/* ---- stderr capture, to check that error messages say what went wrong ---- */

static int saved_stderr = -1;
static char cap_path[64];

static void capture_start(void) {
    strcpy(cap_path, "/tmp/spate_test_h5f_err_XXXXXX");
    int fd = mkstemp(cap_path);
    assert_true(fd >= 0);
    fflush(stderr);
    saved_stderr = dup(STDERR_FILENO);
    dup2(fd, STDERR_FILENO);
    close(fd);
}

/* returns the captured text (malloc'ed) and restores stderr; the text is echoed for the log */
static char *capture_end(void) {
    fflush(stderr);
    dup2(saved_stderr, STDERR_FILENO);
    close(saved_stderr);
    size_t n;
    char *s = slurp(cap_path, &n);
    unlink(cap_path);
    assert_non_null(s);
    fprintf(stderr, "[captured] %s", s);
    return s;
}

#define assert_contains(hay, needle)                                                           \
    do {                                                                                       \
        if (!strstr((hay), (needle))) fail_msg("expected \"%s\" in \"%s\"", (needle), (hay)); \
    } while (0)

/* ---- data makers ---- */

static void fill_particles(part_set *ps, int dim, size_t n) {
    assert_int_equal(part_alloc(ps, dim, n), 0);
    ps->n = n;
    ps->dx = 0.01;
    ps->h = 0.013;
    for (size_t i = 0; i < n; i++) {
        for (int d = 0; d < dim; d++) {
            ps->x[d][i] = 0.5 * (double)i + d + 0.125;
            ps->v[d][i] = -0.25 * (double)i + 3 * d;
        }
        ps->rho[i] = 1000.0 + 0.001 * (double)i;
        ps->p[i] = 9.81 * (double)i;
        ps->mass[i] = 0.1 + 1e-6 * (double)i;
        ps->id[i] = (int32_t)(7 * i + 1);
        ps->kind[i] = (uint8_t)(i % 3);
    }
}

static void assert_particles_equal(const part_set *a, const part_set *b) {
    assert_int_equal(a->dim, b->dim);
    assert_int_equal(a->n, b->n);
    assert_true(a->dx == b->dx);
    assert_true(a->h == b->h);
    for (size_t i = 0; i < a->n; i++) {
        for (int d = 0; d < a->dim; d++) {
            assert_true(a->x[d][i] == b->x[d][i]);
            assert_true(a->v[d][i] == b->v[d][i]);
        }
        assert_true(a->rho[i] == b->rho[i]);
        assert_true(a->p[i] == b->p[i]);
        assert_true(a->mass[i] == b->mass[i]);
        assert_int_equal(a->id[i], b->id[i]);
        assert_int_equal(a->kind[i], b->kind[i]);
    }
}

/* layout of a dataset: 1 if chunked with shuffle + deflate, 0 if contiguous, -1 otherwise */
static int layout_of(const char *path, const char *ds) {
    hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    assert_true(f >= 0);
    hid_t d = H5Dopen2(f, ds, H5P_DEFAULT);
    assert_true(d >= 0);
    hid_t pl = H5Dget_create_plist(d);
    int r = -1;
    H5D_layout_t lay = H5Pget_layout(pl);
    if (lay == H5D_CONTIGUOUS && H5Pget_nfilters(pl) == 0) r = 0;
    if (lay == H5D_CHUNKED && H5Pget_nfilters(pl) == 2) {
        unsigned flags, cd[8];
        size_t ncd = 8;
        char name[32];
        unsigned fc;
        H5Z_filter_t f0 = H5Pget_filter2(pl, 0, &flags, &ncd, cd, sizeof name, name, &fc);
        ncd = 8;
        H5Z_filter_t f1 = H5Pget_filter2(pl, 1, &flags, &ncd, cd, sizeof name, name, &fc);
        if (f0 == H5Z_FILTER_SHUFFLE && f1 == H5Z_FILTER_DEFLATE && ncd >= 1 && cd[0] == 4) r = 1;
    }
    H5Pclose(pl);
    H5Dclose(d);
    H5Fclose(f);
    return r;
}

/* ---- particles ---- */

static void test_particles_roundtrip_2d(void **state) {
    const char *p = path_in(state, "p2.h5");
    part_set a, b;
    fill_particles(&a, 2, 2000); /* > 1024: chunked and compressed */
    assert_null(a.x[2]);
    assert_null(a.v[2]);
    assert_int_equal(part_write_file(p, &a, NULL), 0);
    assert_true(file_exists(p));
    char tmp[1200];
    snprintf(tmp, sizeof tmp, "%s.tmp", p);
    assert_false(file_exists(tmp));

    assert_int_equal(part_read_file(p, &b), 0);
    assert_particles_equal(&a, &b);
    assert_null(b.x[2]);
    assert_null(b.v[2]);
    assert_int_equal(b.cap, 2000);

    /* z and vz are in the file as zeros; attributes are on /particles */
    hid_t f = h5f_open(p, "particles", PART_SCHEMA_VERSION);
    assert_true(f >= 0);
    double *z;
    size_t n;
    assert_int_equal(h5f_read_f64(f, "particles/z", &z, &n), 0);
    assert_int_equal(n, 2000);
    for (size_t i = 0; i < n; i++) assert_true(z[i] == 0.0);
    free(z);
    assert_int_equal(h5f_read_f64(f, "particles/vz", &z, &n), 0);
    assert_int_equal(n, 2000);
    for (size_t i = 0; i < n; i++) assert_true(z[i] == 0.0);
    free(z);
    int64_t dim, count;
    assert_int_equal(h5f_attr_get_i64(f, "particles", "dim", &dim, 1), 0);
    assert_int_equal(h5f_attr_get_i64(f, "particles", "count", &count, 1), 0);
    assert_int_equal(dim, 2);
    assert_int_equal(count, 2000);
    /* no metadata given: defaults */
    char *s;
    double origin[3] = {1, 1, 1};
    assert_int_equal(h5f_attr_get_str(f, ".", "crs_wkt", &s), 0);
    assert_string_equal(s, "");
    free(s);
    assert_int_equal(h5f_attr_get_f64(f, ".", "origin", origin, 3), 0);
    assert_true(origin[0] == 0 && origin[1] == 0 && origin[2] == 0);
    h5f_close(f);

    assert_int_equal(layout_of(p, "/particles/x"), 1);
    assert_int_equal(layout_of(p, "/particles/kind"), 1);
    part_free(&a);
    part_free(&b);
    assert_null(b.rho);
}

static void test_particles_roundtrip_3d(void **state) {
    const char *p = path_in(state, "p3.h5");
    part_set a, b;
    fill_particles(&a, 3, 10); /* small: contiguous */
    const char *wkt = "PROJCS[\"WGS 84 / UTM zone 31N\"]";
    h5f_meta meta = {wkt, {500000.0, 4649776.0, 12.5}, "case.ini sha=0123456789abcdef\n"};
    assert_int_equal(part_write_file(p, &a, &meta), 0);
    assert_int_equal(part_read_file(p, &b), 0);
    assert_particles_equal(&a, &b);
    assert_non_null(b.x[2]);
    assert_non_null(b.v[2]);

    hid_t f = h5f_open(p, "particles", PART_SCHEMA_VERSION);
    assert_true(f >= 0);
    char *s;
    assert_int_equal(h5f_attr_get_str(f, ".", "spate_kind", &s), 0);
    assert_string_equal(s, "particles");
    free(s);
    assert_int_equal(h5f_attr_get_str(f, ".", "crs_wkt", &s), 0);
    assert_string_equal(s, wkt);
    free(s);
    assert_int_equal(h5f_attr_get_str(f, ".", "inputs", &s), 0);
    assert_string_equal(s, "case.ini sha=0123456789abcdef\n");
    free(s);
    assert_int_equal(h5f_attr_get_str(f, ".", "created_by", &s), 0);
    assert_string_equal(s, "spate-test " SPATE_VERSION);
    free(s);
    double origin[3];
    assert_int_equal(h5f_attr_get_f64(f, ".", "origin", origin, 3), 0);
    assert_true(origin[0] == 500000.0 && origin[1] == 4649776.0 && origin[2] == 12.5);
    int64_t ver;
    assert_int_equal(h5f_attr_get_i64(f, ".", "schema_version", &ver, 1), 0);
    assert_int_equal(ver, PART_SCHEMA_VERSION);
    double dx;
    assert_int_equal(h5f_attr_get_f64(f, "particles", "dx", &dx, 1), 0);
    assert_true(dx == 0.01);
    /* wrong count of values is an error */
    assert_int_equal(h5f_attr_get_f64(f, ".", "origin", origin, 2), -1);
    h5f_close(f);

    assert_int_equal(layout_of(p, "/particles/x"), 0);
    part_free(&a);
    part_free(&b);
}

static void test_particles_empty(void **state) {
    const char *p = path_in(state, "empty.h5");
    part_set a, b;
    assert_int_equal(part_alloc(&a, 3, 0), 0);
    assert_int_equal(part_write_file(p, &a, NULL), 0);
    assert_int_equal(part_read_file(p, &b), 0);
    assert_int_equal(b.n, 0);
    assert_int_equal(b.dim, 3);
    part_free(&a);
    part_free(&b);
}

static void test_part_reserve_keeps_contents(void **state) {
    (void)state;
    part_set a;
    fill_particles(&a, 2, 5);
    assert_int_equal(part_reserve(&a, 3), 0); /* no shrink */
    assert_int_equal(a.cap, 5);
    assert_int_equal(part_reserve(&a, 100), 0);
    assert_true(a.cap >= 100);
    for (size_t i = 0; i < 5; i++) {
        assert_true(a.x[0][i] == 0.5 * (double)i + 0.125);
        assert_int_equal(a.id[i], (int32_t)(7 * i + 1));
    }
    for (size_t i = 5; i < 100; i++) {
        assert_true(a.rho[i] == 0.0);
        assert_int_equal(a.kind[i], 0);
    }
    assert_null(a.x[2]);
    part_free(&a);
    assert_null(a.rho);
    capture_start();
    int rc = part_alloc(&a, 4, 10); /* dim must be 2 or 3 */
    char *msg = capture_end();
    assert_int_equal(rc, -1);
    assert_null(a.x[0]);
    assert_contains(msg, "dimension 4: must be 2 or 3");
    free(msg);
}

/* ---- boundary ---- */

static void test_boundary_roundtrip_2d(void **state) {
    const char *p = path_in(state, "b2.h5");
    boundary_set a, b;
    boundary_init(&a, 2);
    for (int i = 0; i < 4; i++) assert_int_equal(boundary_add_vertex(&a, i, i * i, 99.0), i);
    assert_true(a.vert[2] == 0.0); /* z forced to 0 in 2D */
    double vel[3] = {1.5, 0, 0};
    for (int i = 0; i < 3; i++) {
        int32_t idx[2] = {i, i + 1};
        assert_int_equal(boundary_add_face(&a, idx, 2, i % 2, i == 1 ? vel : NULL, 10 + i), i);
    }
    int32_t tri[3] = {0, 1, 2};
    assert_int_equal(boundary_add_face(&a, tri, 3, 0, NULL, 0), -1); /* 3 vertices in 2D */
    int32_t bad[2] = {0, 4};
    assert_int_equal(boundary_add_face(&a, bad, 2, 0, NULL, 0), -1); /* index out of range */
    assert_int_equal(a.nf, 3);

    assert_int_equal(boundary_write_file(p, &a, NULL), 0);
    assert_int_equal(boundary_read_file(p, &b), 0);
    assert_int_equal(b.dim, 2);
    assert_int_equal(b.nv, 4);
    assert_int_equal(b.nf, 3);
    assert_memory_equal(a.vert, b.vert, 4 * 3 * sizeof(double));
    assert_memory_equal(a.face, b.face, 3 * 4 * sizeof(int32_t));
    assert_memory_equal(a.slip, b.slip, 3);
    assert_memory_equal(a.vel, b.vel, 3 * 3 * sizeof(double));
    assert_memory_equal(a.group, b.group, 3 * sizeof(int32_t));
    assert_int_equal(b.face[4 * 1 + 2], -1);
    assert_true(b.vel[3] == 1.5);
    assert_int_equal(b.slip[1], 1);
    /* the read set can grow */
    assert_int_equal(boundary_add_vertex(&b, 9, 9, 0), 4);
    int32_t idx[2] = {3, 4};
    assert_int_equal(boundary_add_face(&b, idx, 2, 0, NULL, 0), 3);
    boundary_free(&a);
    boundary_free(&b);
}

static void test_boundary_roundtrip_3d(void **state) {
    const char *p = path_in(state, "b3.h5");
    boundary_set a, b;
    boundary_init(&a, 3);
    /* enough faces to go over the chunking threshold on /boundary/faces */
    for (int i = 0; i < 400; i++) boundary_add_vertex(&a, i, 2.0 * i, -0.5 * i);
    for (int i = 0; i + 3 < 400; i++) {
        int32_t q[4] = {i, i + 1, i + 2, i + 3};
        double vel[3] = {0, 0, 0.1 * i};
        assert_true(boundary_add_face(&a, q, (i % 2) ? 4 : 3, 1, vel, i % 5) >= 0);
    }
    int32_t seg[2] = {0, 1};
    assert_int_equal(boundary_add_face(&a, seg, 2, 0, NULL, 0), -1); /* 2 vertices in 3D */
    assert_int_equal(a.nf, 397);
    assert_int_equal(boundary_write_file(p, &a, NULL), 0);
    assert_int_equal(boundary_read_file(p, &b), 0);
    assert_int_equal(b.dim, 3);
    assert_int_equal(b.nv, 400);
    assert_int_equal(b.nf, 397);
    assert_memory_equal(a.vert, b.vert, 400 * 3 * sizeof(double));
    assert_memory_equal(a.face, b.face, 397 * 4 * sizeof(int32_t));
    assert_memory_equal(a.vel, b.vel, 397 * 3 * sizeof(double));
    assert_memory_equal(a.group, b.group, 397 * sizeof(int32_t));
    assert_int_equal(b.face[3], -1);  /* face 0 is a triangle */
    assert_int_equal(b.face[7], 4);   /* face 1 a quad */
    assert_int_equal(layout_of(p, "/boundary/faces"), 1);
    assert_int_equal(layout_of(p, "/boundary/group"), 0);
    boundary_free(&a);
    boundary_free(&b);
}

/* a boundary file written by hand with a face index past the vertices */
static void test_boundary_bad_index_rejected(void **state) {
    const char *p = path_in(state, "bad.h5");
    h5f_writer w;
    assert_int_equal(h5f_create(&w, p, "boundary", BOUNDARY_SCHEMA_VERSION, NULL), 0);
    double v[6] = {0, 0, 0, 1, 0, 0};
    int32_t face[4] = {0, 2, -1, -1};
    uint8_t slip[1] = {0};
    double vel[3] = {0, 0, 0};
    int32_t grp[1] = {0};
    int64_t dim = 2;
    assert_int_equal(h5f_write_f64_2d(w.file, "boundary/vertices", v, 2, 3), 0);
    assert_int_equal(h5f_write_i32_2d(w.file, "boundary/faces", face, 1, 4), 0);
    assert_int_equal(h5f_write_u8(w.file, "boundary/slip", slip, 1), 0);
    assert_int_equal(h5f_write_f64_2d(w.file, "boundary/velocity", vel, 1, 3), 0);
    assert_int_equal(h5f_write_i32(w.file, "boundary/group", grp, 1), 0);
    assert_int_equal(h5f_attr_set_i64(w.file, "boundary", "dim", &dim, 1), 0);
    assert_int_equal(h5f_commit(&w), 0);
    boundary_set b;
    capture_start();
    int rc = boundary_read_file(p, &b);
    char *msg = capture_end();
    assert_int_equal(rc, -1);
    assert_contains(msg, "bad.h5");
    assert_contains(msg, "/boundary/faces");
    assert_contains(msg, "vertex index 2 outside [0, 2)");
    free(msg);
    assert_null(b.vert);
    assert_null(b.face);
}

/* ---- kind, version and missing data ---- */

/* Fills a (fill_particles: dim, n) and starts the particle file p of schema `version` with it,
 * left open in w for the test to change before h5f_commit; the caller frees a. */
static void start_particle_file(h5f_writer *w, const char *p, int version, part_set *a, int dim,
                                size_t n) {
    fill_particles(a, dim, n);
    assert_int_equal(h5f_create(w, p, "particles", version, NULL), 0);
    assert_int_equal(part_write_group(w->file, a), 0);
}

/* Reads the particle file p into b: it must fail with `want` in the message on stderr. Returns
 * the whole message (malloc'ed) for further checks. */
static char *read_fails(const char *p, part_set *b, const char *want) {
    capture_start();
    int rc = part_read_file(p, b);
    char *msg = capture_end();
    assert_int_equal(rc, -1);
    assert_contains(msg, want);
    return msg;
}

static void test_wrong_kind_rejected(void **state) {
    const char *p = path_in(state, "scene.h5");
    boundary_set a;
    boundary_init(&a, 2);
    boundary_add_vertex(&a, 0, 0, 0);
    boundary_add_vertex(&a, 1, 0, 0);
    int32_t seg[2] = {0, 1};
    boundary_add_face(&a, seg, 2, 0, NULL, 0);
    assert_int_equal(boundary_write_file(p, &a, NULL), 0);
    boundary_free(&a);

    part_set ps;
    capture_start();
    int rc = part_read_file(p, &ps);
    hid_t f = h5f_open(p, "particles", PART_SCHEMA_VERSION);
    char *msg = capture_end();
    assert_int_equal(rc, -1);
    assert_true(f < 0);
    assert_null(ps.rho);
    assert_contains(msg, "scene.h5: expected a 'particles' file (schema 1), found kind 'boundary' "
                         "(schema 1)");
    free(msg);
    /* the right kind opens */
    f = h5f_open(p, "boundary", BOUNDARY_SCHEMA_VERSION);
    assert_true(f >= 0);
    h5f_close(f);
}

static void test_wrong_version_rejected(void **state) {
    const char *p = path_in(state, "future.h5");
    part_set a, b;
    h5f_writer w;
    start_particle_file(&w, p, PART_SCHEMA_VERSION + 1, &a, 2, 3);
    assert_int_equal(h5f_commit(&w), 0);
    part_free(&a);

    free(read_fails(p, &b, "future.h5: expected a 'particles' file (schema 1), found kind "
                           "'particles' (schema 2)"));
    hid_t f = h5f_open(p, "particles", PART_SCHEMA_VERSION + 1);
    assert_true(f >= 0);
    h5f_close(f);
}

static void test_missing_dataset_rejected(void **state) {
    const char *p = path_in(state, "particles.h5");
    part_set a, b;
    h5f_writer w;
    start_particle_file(&w, p, PART_SCHEMA_VERSION, &a, 3, 4);
    assert_int_equal(H5Ldelete(w.file, "particles/rho", H5P_DEFAULT), 0);
    assert_int_equal(h5f_commit(&w), 0);
    part_free(&a);

    char *msg = read_fails(p, &b, "particles.h5: dataset /particles/rho: not found");
    assert_null(strstr(msg, "HDF5-DIAG")); /* HDF5's own error stack is not printed */
    free(msg);
    assert_null(b.x[0]);
    assert_int_equal(b.n, 0);
}

static void test_length_mismatch_rejected(void **state) {
    const char *p = path_in(state, "short.h5");
    part_set a, b;
    h5f_writer w;
    start_particle_file(&w, p, PART_SCHEMA_VERSION, &a, 2, 6);
    assert_int_equal(H5Ldelete(w.file, "particles/p", H5P_DEFAULT), 0);
    assert_int_equal(h5f_write_f64(w.file, "particles/p", a.p, 5), 0);
    assert_int_equal(h5f_commit(&w), 0);
    part_free(&a);

    free(read_fails(p, &b, "short.h5: dataset /particles/p: length 5 differs from /particles count 6"));
}

static void test_bad_dim_rejected(void **state) {
    const char *p = path_in(state, "dim.h5");
    part_set a, b;
    h5f_writer w;
    start_particle_file(&w, p, PART_SCHEMA_VERSION, &a, 2, 2);
    int64_t dim = 4;
    assert_int_equal(h5f_attr_set_i64(w.file, "particles", "dim", &dim, 1), 0); /* replaces */
    assert_int_equal(h5f_commit(&w), 0);
    part_free(&a);
    free(read_fails(p, &b, "dim.h5: group /particles: attribute 'dim' is 4: must be 2 or 3"));
}

static void test_missing_and_non_hdf5_files(void **state) {
    const char *p = path_in(state, "nothere.h5");
    char missing[1100];
    strcpy(missing, p);
    const char *t = path_in(state, "foo.h5");
    write_text(t, "this is not HDF5\n");
    part_set ps;
    capture_start();
    int r1 = part_read_file(missing, &ps);
    hid_t f = h5f_open(t, "particles", 1);
    char *msg = capture_end();
    assert_int_equal(r1, -1);
    assert_true(f < 0);
    char want[1200];
    snprintf(want, sizeof want, "%s: cannot open: No such file or directory", missing);
    assert_contains(msg, want);
    assert_contains(msg, "foo.h5: not an HDF5 file");
    free(msg);
}

/* ---- atomic writes ---- */

static void test_abort_leaves_nothing(void **state) {
    const char *p0 = path_in(state, "aborted.h5");
    char p[1100], tmp[1200];
    strcpy(p, p0);
    snprintf(tmp, sizeof tmp, "%s.tmp", p);
    h5f_writer w;
    assert_int_equal(h5f_create(&w, p, "particles", PART_SCHEMA_VERSION, NULL), 0);
    assert_true(file_exists(tmp));
    assert_false(file_exists(p));
    double x[3] = {1, 2, 3};
    assert_int_equal(h5f_write_f64(w.file, "particles/x", x, 3), 0);
    h5f_abort(&w);
    assert_false(file_exists(tmp));
    assert_false(file_exists(p));
    h5f_abort(&w); /* a second abort is harmless */
    capture_start();
    int rc = h5f_commit(&w); /* nothing left to commit */
    char *msg = capture_end();
    assert_int_equal(rc, -1);
    assert_contains(msg, "not open for writing");
    free(msg);
    assert_false(file_exists(p));
}

static void test_abort_keeps_existing_file(void **state) {
    const char *p0 = path_in(state, "keep.h5");
    char p[1100], tmp[1200];
    strcpy(p, p0);
    snprintf(tmp, sizeof tmp, "%s.tmp", p);
    part_set a, b, c;
    fill_particles(&a, 3, 8);
    assert_int_equal(part_write_file(p, &a, NULL), 0);
    size_t n0, n1;
    char *before = slurp(p, &n0);
    assert_non_null(before);

    fill_particles(&b, 3, 50);
    h5f_writer w;
    assert_int_equal(h5f_create(&w, p, "particles", PART_SCHEMA_VERSION, NULL), 0);
    assert_int_equal(part_write_group(w.file, &b), 0);
    h5f_abort(&w);
    assert_false(file_exists(tmp));
    char *after = slurp(p, &n1);
    assert_non_null(after);
    assert_int_equal(n0, n1);
    assert_memory_equal(before, after, n0);
    free(before);
    free(after);
    assert_int_equal(part_read_file(p, &c), 0);
    assert_particles_equal(&a, &c);
    part_free(&a);
    part_free(&b);
    part_free(&c);
}

static void test_commit_replaces_existing_file(void **state) {
    const char *p0 = path_in(state, "replace.h5");
    char p[1100], tmp[1200];
    strcpy(p, p0);
    snprintf(tmp, sizeof tmp, "%s.tmp", p);
    part_set a, b, c;
    fill_particles(&a, 2, 5);
    assert_int_equal(part_write_file(p, &a, NULL), 0);
    fill_particles(&b, 3, 7);
    b.dx = 0.5;
    assert_int_equal(part_write_file(p, &b, NULL), 0);
    assert_false(file_exists(tmp));
    assert_int_equal(part_read_file(p, &c), 0);
    assert_int_equal(c.n, 7);
    assert_int_equal(c.dim, 3);
    assert_true(c.dx == 0.5);
    assert_particles_equal(&b, &c);
    part_free(&a);
    part_free(&b);
    part_free(&c);
}

static void test_create_in_missing_dir_fails(void **state) {
    const char *p = path_in(state, "no/such/dir/x.h5");
    h5f_writer w;
    capture_start();
    int rc = h5f_create(&w, p, "particles", 1, NULL);
    char *msg = capture_end();
    assert_int_equal(rc, -1);
    assert_contains(msg, "x.h5.tmp: cannot create: No such file or directory");
    free(msg);
}

/* ---- generic datasets and attributes ---- */

static void test_datasets_and_errors(void **state) {
    const char *p0 = path_in(state, "ds.h5");
    char p[1100];
    strcpy(p, p0);
    h5f_writer w;
    assert_int_equal(h5f_create(&w, p, "grids", 1, NULL), 0);
    float fl[3] = {1.5f, 2.5f, -3.0f};
    int32_t m[6] = {1, 2, 3, 4, 5, 6};
    assert_int_equal(h5f_write_f32(w.file, "a/b/c/f", fl, 3), 0); /* intermediate groups */
    assert_int_equal(h5f_write_i32_2d(w.file, "grid/m", m, 2, 3), 0);
    assert_int_equal(h5f_attr_set_str(w.file, "grid/m", "units", "m"), 0);
    capture_start();
    int dup = h5f_write_f32(w.file, "a/b/c/f", fl, 3);
    char *msg = capture_end();
    assert_int_equal(dup, -1);
    assert_contains(msg, "dataset /a/b/c/f: already exists");
    free(msg);
    assert_int_equal(h5f_commit(&w), 0);

    hid_t f = h5f_open(p, "grids", 1);
    assert_true(f >= 0);
    assert_true(h5f_exists(f, "a/b/c/f"));
    assert_true(h5f_exists(f, "/a/b"));
    assert_false(h5f_exists(f, "a/x/c/f"));
    assert_false(h5f_exists(f, "a/b/c/f/g"));
    double *d;
    size_t n, rows, cols;
    assert_int_equal(h5f_read_f64(f, "a/b/c/f", &d, &n), 0); /* float -> double */
    assert_int_equal(n, 3);
    assert_true(d[0] == 1.5 && d[1] == 2.5 && d[2] == -3.0);
    free(d);
    int32_t *mi;
    assert_int_equal(h5f_read_i32_2d(f, "grid/m", &mi, &rows, &cols), 0);
    assert_int_equal(rows, 2);
    assert_int_equal(cols, 3);
    assert_memory_equal(mi, m, sizeof m);
    free(mi);
    char *s;
    assert_int_equal(h5f_attr_get_str(f, "grid/m", "units", &s), 0);
    assert_string_equal(s, "m");
    free(s);

    capture_start();
    int r1 = h5f_read_i32(f, "grid/m", &mi, &n);        /* rank 2, not 1 */
    int r2 = h5f_read_i32(f, "a/b/c/f", &mi, &n);       /* float, not integer */
    int r3 = h5f_read_f64(f, "a/b", &d, &n);            /* a group */
    int r4 = h5f_attr_get_str(f, "grid/m", "nope", &s); /* missing attribute */
    msg = capture_end();
    assert_int_equal(r1, -1);
    assert_int_equal(r2, -1);
    assert_int_equal(r3, -1);
    assert_int_equal(r4, -1);
    assert_contains(msg, "ds.h5: dataset /grid/m: expected rank 1, found rank 2");
    assert_contains(msg, "ds.h5: dataset /a/b/c/f: expected integer data, found float data");
    assert_contains(msg, "ds.h5: dataset /a/b: is not a dataset");
    assert_contains(msg, "ds.h5: attribute 'nope' of /grid/m: not found");
    free(msg);
    h5f_close(f);
}

/* ---- input lines ---- */

static void test_input_line_hash(void **state) {
    const char *pa = path_in(state, "a.txt");
    char a[1100];
    strcpy(a, pa);
    write_text(a, "a");
    char b[1100];
    strcpy(b, path_in(state, "b.txt"));
    write_text(b, "b");
    char c[1100];
    strcpy(c, path_in(state, "c.txt"));
    write_text(c, "a");
    char e[1100];
    strcpy(e, path_in(state, "e.txt"));
    write_text(e, "");

    char buf[256] = "";
    assert_int_equal(h5f_input_line(buf, sizeof buf, "case.ini", a), 0);
    /* FNV-1a 64 of "a" is af63dc4c8601ec8c */
    assert_string_equal(buf, "case.ini sha=af63dc4c8601ec8c\n");
    char one[256] = "", two[256] = "", three[256] = "";
    assert_int_equal(h5f_input_line(one, sizeof one, "x", a), 0);
    assert_int_equal(h5f_input_line(two, sizeof two, "x", b), 0);
    assert_int_equal(h5f_input_line(three, sizeof three, "x", c), 0);
    assert_string_not_equal(one, two);
    assert_string_equal(one, three);
    /* appends, and the empty file hashes to the offset basis */
    assert_int_equal(h5f_input_line(buf, sizeof buf, "empty", e), 0);
    assert_string_equal(buf, "case.ini sha=af63dc4c8601ec8c\nempty sha=cbf29ce484222325\n");

    char small[20] = "";
    capture_start();
    int r1 = h5f_input_line(small, sizeof small, "case.ini", a); /* does not fit */
    int r2 = h5f_input_line(buf, sizeof buf, "gone", path_in(state, "gone.txt"));
    char *msg = capture_end();
    assert_int_equal(r1, -1);
    assert_string_equal(small, "");
    assert_int_equal(r2, -1);
    assert_contains(msg, "gone.txt: cannot open: No such file or directory");
    free(msg);
    assert_string_equal(buf, "case.ini sha=af63dc4c8601ec8c\nempty sha=cbf29ce484222325\n");
}

int main(void) {
    log_init("test");
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_particles_roundtrip_2d, setup, teardown),
        cmocka_unit_test_setup_teardown(test_particles_roundtrip_3d, setup, teardown),
        cmocka_unit_test_setup_teardown(test_particles_empty, setup, teardown),
        cmocka_unit_test_setup_teardown(test_part_reserve_keeps_contents, setup, teardown),
        cmocka_unit_test_setup_teardown(test_boundary_roundtrip_2d, setup, teardown),
        cmocka_unit_test_setup_teardown(test_boundary_roundtrip_3d, setup, teardown),
        cmocka_unit_test_setup_teardown(test_boundary_bad_index_rejected, setup, teardown),
        cmocka_unit_test_setup_teardown(test_wrong_kind_rejected, setup, teardown),
        cmocka_unit_test_setup_teardown(test_wrong_version_rejected, setup, teardown),
        cmocka_unit_test_setup_teardown(test_missing_dataset_rejected, setup, teardown),
        cmocka_unit_test_setup_teardown(test_length_mismatch_rejected, setup, teardown),
        cmocka_unit_test_setup_teardown(test_bad_dim_rejected, setup, teardown),
        cmocka_unit_test_setup_teardown(test_missing_and_non_hdf5_files, setup, teardown),
        cmocka_unit_test_setup_teardown(test_abort_leaves_nothing, setup, teardown),
        cmocka_unit_test_setup_teardown(test_abort_keeps_existing_file, setup, teardown),
        cmocka_unit_test_setup_teardown(test_commit_replaces_existing_file, setup, teardown),
        cmocka_unit_test_setup_teardown(test_create_in_missing_dir_fails, setup, teardown),
        cmocka_unit_test_setup_teardown(test_datasets_and_errors, setup, teardown),
        cmocka_unit_test_setup_teardown(test_input_line_hash, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
