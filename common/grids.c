/* grids: the flood fields of run/grids.h5 (see grids.h and docs/file-formats.md, "grids").
 * The 2D fields go through h5f's typed datasets; the float32 series (nt x ny x nx) are written and
 * read here with the raw HDF5 API under h5f.c's storage rules: little-endian types, chunked one
 * time slice per chunk (always, so a series can grow), shuffled and deflated at h5f_deflate()'s
 * level, HDF5's own error printing off and each failure reported once as
 * "<file>: <object>: <cause>". */
#include "grids.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "log.h"

#define GRD_DEFAULT_THRESHOLD 0.05 /* m, the [outputs] threshold default */

const char *const grd_field_names[GRD_NFIELDS] = {
    "terrain_z", "max_depth", "max_q", "max_speed", "max_level", "arrival", "t_max_depth",
    "wet_duration", "max_hazard"};

static const char *const series_names[3] = {"depth", "qx", "qy"};

/* ---- memory ---- */

/* Initial value of a field: terrain NaN (no terrain), maxima and the duration 0, times NaN. */
static double field_init(int f) {
    return (f == GRD_TERRAIN_Z || f == GRD_ARRIVAL || f == GRD_T_MAX_DEPTH) ? NAN : 0.0;
}

int grd_alloc(grd_set *g, size_t nx, size_t ny, const double gt[6]) {
    memset(g, 0, sizeof *g);
    if (nx == 0 || ny == 0 || nx > SIZE_MAX / sizeof(double) / ny) {
        log_error("flood grids: bad size %zu x %zu", nx, ny);
        return -1;
    }
    for (int f = 0; f < GRD_NFIELDS; f++) {
        g->field[f] = malloc(nx * ny * sizeof(double));
        if (!g->field[f]) {
            log_error("flood grids: out of memory for %zu x %zu cells", nx, ny);
            grd_free(g);
            return -1;
        }
        double v = field_init(f);
        for (size_t i = 0; i < nx * ny; i++) g->field[f][i] = v;
    }
    g->nx = nx;
    g->ny = ny;
    memcpy(g->gt, gt, sizeof g->gt);
    g->threshold = GRD_DEFAULT_THRESHOLD;
    return 0;
}

/* Grows *p to n elements of size sz (realloc keeps the old block on failure). */
static int grow(void **p, size_t n, size_t sz) {
    if (n > SIZE_MAX / sz) return -1;
    void *q = realloc(*p, n * sz);
    if (!q) return -1;
    *p = q;
    return 0;
}

int grd_append(grd_set *g, double t, const float *depth, const float *qx, const float *qy) {
    size_t nc = g->nx * g->ny;
    if (nc == 0 || !depth || !qx || !qy) {
        log_error("flood grids: append at t = %g s: grid not allocated or no data given", t);
        return -1;
    }
    if (g->nt > 0 && !(t > g->time[g->nt - 1])) {
        log_error("flood grids: append at t = %g s: times must increase (last %g s)", t,
                  g->time[g->nt - 1]);
        return -1;
    }
    size_t n = g->nt + 1;
    if (n > SIZE_MAX / nc || grow((void **)&g->time, n, sizeof *g->time) < 0 ||
        grow((void **)&g->depth, n * nc, sizeof(float)) < 0 ||
        grow((void **)&g->qx, n * nc, sizeof(float)) < 0 ||
        grow((void **)&g->qy, n * nc, sizeof(float)) < 0) {
        log_error("flood grids: append at t = %g s: out of memory for %zu times of %zu cells", t,
                  n, nc);
        return -1;
    }
    g->time[g->nt] = t;
    memcpy(g->depth + g->nt * nc, depth, nc * sizeof(float));
    memcpy(g->qx + g->nt * nc, qx, nc * sizeof(float));
    memcpy(g->qy + g->nt * nc, qy, nc * sizeof(float));
    g->nt = n;
    return 0;
}

void grd_free(grd_set *g) {
    if (!g) return;
    for (int f = 0; f < GRD_NFIELDS; f++) free(g->field[f]);
    free(g->crs_wkt);
    free(g->time);
    free(g->depth);
    free(g->qx);
    free(g->qy);
    memset(g, 0, sizeof *g);
}

/* ---- the raw-HDF5 series ---- */

typedef struct {
    H5E_auto2_t fn;
    void *data;
} grd_quiet;

static grd_quiet quiet_on(void) {
    grd_quiet s = {NULL, NULL};
    H5Eget_auto2(H5E_DEFAULT, &s.fn, &s.data);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    return s;
}

static void quiet_off(grd_quiet s) { H5Eset_auto2(H5E_DEFAULT, s.fn, s.data); }

/* Writes one float32 series (nt x ny x nx) as /grids/series/<name>: the time axis is extensible
 * (so a zero-length series is a valid chunked dataset), one chunk per time slice. */
static int write_series(hid_t file, const char *fname, const char *name, const float *data,
                        size_t nt, size_t ny, size_t nx) {
    char path[128];
    snprintf(path, sizeof path, "grids/series/%s", name);
    hsize_t dims[3] = {nt, ny, nx}, maxd[3] = {H5S_UNLIMITED, ny, nx}, ch[3] = {1, ny, nx};
    grd_quiet q = quiet_on();
    int rc = -1;
    hid_t space = H5Screate_simple(3, dims, maxd), dcpl = H5Pcreate(H5P_DATASET_CREATE),
          ds = H5I_INVALID_HID;
    if (space < 0 || dcpl < 0 || H5Pset_chunk(dcpl, 3, ch) < 0 || H5Pset_shuffle(dcpl) < 0 ||
        (h5f_deflate() > 0 && H5Pset_deflate(dcpl, (unsigned)h5f_deflate()) < 0)) {
        log_error("%s: dataset /%s: cannot set chunking/compression", fname, path);
        goto out;
    }
    ds = H5Dcreate2(file, path, H5T_IEEE_F32LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    if (ds < 0) {
        log_error("%s: dataset /%s: cannot create", fname, path);
        goto out;
    }
    if (nt > 0 && H5Dwrite(ds, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) {
        log_error("%s: dataset /%s: cannot write %zu x %zu x %zu values", fname, path, nt, ny, nx);
        goto out;
    }
    rc = 0;
out:
    if (ds >= 0) H5Dclose(ds);
    if (dcpl >= 0) H5Pclose(dcpl);
    if (space >= 0) H5Sclose(space);
    quiet_off(q);
    return rc;
}

/* Reads /grids/series/<name>, which must be nt x ny x nx, into a malloc'ed buffer (*data stays
 * NULL when nt = 0). */
static int read_series(hid_t file, const char *fname, const char *name, float **data, size_t nt,
                       size_t ny, size_t nx) {
    char path[128];
    snprintf(path, sizeof path, "grids/series/%s", name);
    *data = NULL;
    if (!h5f_exists(file, path)) {
        log_error("%s: dataset /%s: not found", fname, path);
        return -1;
    }
    grd_quiet q = quiet_on();
    int rc = -1;
    hid_t ds = H5Dopen2(file, path, H5P_DEFAULT), space = H5I_INVALID_HID,
          type = H5I_INVALID_HID;
    if (ds < 0) {
        log_error("%s: dataset /%s: cannot open", fname, path);
        goto out;
    }
    type = H5Dget_type(ds);
    space = H5Dget_space(ds);
    if (type < 0 || H5Tget_class(type) != H5T_FLOAT) {
        log_error("%s: dataset /%s: expected floating-point values", fname, path);
        goto out;
    }
    hsize_t dims[3] = {0, 0, 0};
    int rank = space >= 0 ? H5Sget_simple_extent_ndims(space) : -1;
    if (rank != 3 || H5Sget_simple_extent_dims(space, dims, NULL) < 0 || dims[0] != nt ||
        dims[1] != ny || dims[2] != nx) {
        log_error("%s: dataset /%s: expected %zu x %zu x %zu (times x rows x columns), found "
                  "rank %d (%llu x %llu x %llu)", fname, path, nt, ny, nx, rank,
                  (unsigned long long)dims[0], (unsigned long long)dims[1],
                  (unsigned long long)dims[2]);
        goto out;
    }
    if (nt == 0) {
        rc = 0;
        goto out;
    }
    if (ny * nx > SIZE_MAX / sizeof(float) / nt || !(*data = malloc(nt * ny * nx * sizeof(float)))) {
        log_error("%s: dataset /%s: out of memory for %zu x %zu x %zu values", fname, path, nt, ny,
                  nx);
        goto out;
    }
    if (H5Dread(ds, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, *data) < 0) {
        log_error("%s: dataset /%s: cannot read", fname, path);
        free(*data);
        *data = NULL;
        goto out;
    }
    rc = 0;
out:
    if (type >= 0) H5Tclose(type);
    if (space >= 0) H5Sclose(space);
    if (ds >= 0) H5Dclose(ds);
    quiet_off(q);
    return rc;
}

/* ---- files ---- */

static int write_body(hid_t file, const char *fname, const grd_set *g) {
    char path[64];
    for (int f = 0; f < GRD_NFIELDS; f++) {
        snprintf(path, sizeof path, "grids/%s", grd_field_names[f]);
        if (h5f_write_f64_2d(file, path, g->field[f], g->ny, g->nx) < 0) return -1;
    }
    if (h5f_attr_set_f64(file, "grids", "geotransform", g->gt, 6) < 0 ||
        h5f_attr_set_f64(file, "grids", "threshold", &g->threshold, 1) < 0)
        return -1;
    double none = 0;
    if (h5f_write_f64(file, "grids/series/time", g->nt ? g->time : &none, g->nt) < 0) return -1;
    const float *s[3] = {g->depth, g->qx, g->qy};
    for (int k = 0; k < 3; k++)
        if (write_series(file, fname, series_names[k], s[k], g->nt, g->ny, g->nx) < 0) return -1;
    return 0;
}

int grd_write_file(const char *path, const grd_set *g, const char *inputs) {
    if (!g || g->nx == 0 || g->ny == 0) {
        log_error("%s: flood grids: nothing to write (grid not allocated)", path ? path : "(null)");
        return -1;
    }
    if (g->nt > 0 && (!g->time || !g->depth || !g->qx || !g->qy)) {
        log_error("%s: flood grids: series of %zu times without data", path, g->nt);
        return -1;
    }
    h5f_meta meta = {.crs_wkt = g->crs_wkt, .inputs = inputs};
    memcpy(meta.origin, g->origin, sizeof meta.origin);
    h5f_writer w;
    if (h5f_create(&w, path, "grids", GRD_SCHEMA_VERSION, &meta) < 0) return -1;
    if (write_body(w.file, path, g) < 0) {
        h5f_abort(&w);
        return -1;
    }
    return h5f_commit(&w);
}

/* Reads the 2D fields; the first fixes the grid size and every other must match it. */
static int read_fields(hid_t file, const char *fname, grd_set *g) {
    char path[64];
    for (int f = 0; f < GRD_NFIELDS; f++) {
        snprintf(path, sizeof path, "grids/%s", grd_field_names[f]);
        size_t rows = 0, cols = 0;
        if (h5f_read_f64_2d(file, path, &g->field[f], &rows, &cols) < 0) return -1;
        if (f == 0) {
            if (rows == 0 || cols == 0) {
                log_error("%s: /%s: empty grid (%zu x %zu)", fname, path, rows, cols);
                return -1;
            }
            g->ny = rows;
            g->nx = cols;
        } else if (rows != g->ny || cols != g->nx) {
            log_error("%s: /%s: %zu x %zu cells, but /grids/%s has %zu x %zu", fname, path, rows,
                      cols, grd_field_names[0], g->ny, g->nx);
            return -1;
        }
    }
    return 0;
}

static int read_attrs(hid_t file, const char *fname, grd_set *g) {
    if (h5f_attr_get_f64(file, "grids", "geotransform", g->gt, 6) < 0 ||
        h5f_attr_get_f64(file, "grids", "threshold", &g->threshold, 1) < 0 ||
        h5f_attr_get_str(file, ".", "crs_wkt", &g->crs_wkt) < 0 ||
        h5f_attr_get_f64(file, ".", "origin", g->origin, 3) < 0)
        return -1;
    const double *gt = g->gt;
    if (gt[2] != 0 || gt[4] != 0 || !(gt[1] > 0) || !(gt[5] < 0) || !isfinite(gt[0]) ||
        !isfinite(gt[3])) {
        log_error("%s: /grids geotransform (%g %g %g %g %g %g): not a north-up grid with positive "
                  "cell sizes", fname, gt[0], gt[1], gt[2], gt[3], gt[4], gt[5]);
        return -1;
    }
    return 0;
}

static int read_series_all(hid_t file, const char *fname, grd_set *g) {
    if (h5f_read_f64(file, "grids/series/time", &g->time, &g->nt) < 0) return -1;
    for (size_t i = 1; i < g->nt; i++)
        if (!(g->time[i] > g->time[i - 1])) {
            log_error("%s: /grids/series/time: times must increase (entry %zu: %g after %g)",
                      fname, i, g->time[i], g->time[i - 1]);
            return -1;
        }
    float **s[3] = {&g->depth, &g->qx, &g->qy};
    for (int k = 0; k < 3; k++)
        if (read_series(file, fname, series_names[k], s[k], g->nt, g->ny, g->nx) < 0) return -1;
    if (g->nt == 0) {
        free(g->time);
        g->time = NULL;
    }
    return 0;
}

int grd_read_file(const char *path, grd_set *g) {
    memset(g, 0, sizeof *g);
    hid_t f = h5f_open(path, "grids", GRD_SCHEMA_VERSION);
    if (f < 0) return -1;
    int rc = 0;
    if (read_fields(f, path, g) < 0 || read_attrs(f, path, g) < 0 ||
        read_series_all(f, path, g) < 0)
        rc = -1;
    h5f_close(f);
    if (rc < 0) grd_free(g);
    return rc;
}
