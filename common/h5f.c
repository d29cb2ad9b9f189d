/* h5f: typed HDF5 product files with provenance and atomic writes (see h5f.h and
 * docs/file-formats.md). HDF5's own error printing is switched off while an h5f function runs;
 * every failure is reported once with log_error() as "<file>: <object>: <cause>". */
#include "h5f.h"

#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "log.h"

#define CHUNK_MIN_ELEMS 1024   /* larger datasets are chunked + compressed (unless level 0) */
#define CHUNK_TARGET 65536     /* elements per chunk (512 KiB of doubles) */
static int deflate_level = H5F_DEFLATE_DEFAULT; /* h5f_set_deflate() */

void h5f_set_deflate(int level) {
    deflate_level = level < 0 ? 0 : level > 9 ? 9 : level;
}

int h5f_deflate(void) {
    return deflate_level;
}

/* ---- error handling helpers ---- */

typedef struct {
    H5E_auto2_t fn;
    void *data;
} quiet_state;

/* Switches HDF5's automatic error printing off; h5f reports its own errors. */
static quiet_state quiet_on(void) {
    quiet_state s = {NULL, NULL};
    H5Eget_auto2(H5E_DEFAULT, &s.fn, &s.data);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    return s;
}

static void quiet_off(quiet_state s) { H5Eset_auto2(H5E_DEFAULT, s.fn, s.data); }

typedef struct {
    char *buf;
    size_t cap;
} cause_buf;

/* HDF5's file-driver messages carry the system's message inside a long text ("file write
 * failed: time = ..., error message = 'No space left on device', ..."): the head and that
 * message are kept. */
static void cause_from_desc(cause_buf *c, const char *desc) {
    const char *m = strstr(desc, "error message = '"), *colon = strchr(desc, ':');
    if (!m || !colon || colon > m) {
        snprintf(c->buf, c->cap, "%s", desc);
        return;
    }
    m += strlen("error message = '");
    const char *q = strchr(m, '\'');
    snprintf(c->buf, c->cap, "%.*s: %.*s", (int)(colon - desc), desc, (int)(q ? q - m : (long)strlen(m)), m);
}

static herr_t cause_cb(unsigned n, const H5E_error2_t *e, void *data) {
    cause_buf *c = data;
    if (n == 0) {
        if (e->desc && e->desc[0]) {
            cause_from_desc(c, e->desc);
        } else {
            char msg[256];
            if (H5Eget_msg(e->min_num, NULL, msg, sizeof msg) > 0) snprintf(c->buf, c->cap, "%s", msg);
        }
    }
    return 0;
}

/* The innermost message of the current HDF5 error stack (call right after the failing call). */
static const char *h5_cause(char *buf, size_t cap) {
    cause_buf c = {buf, cap};
    buf[0] = '\0';
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, cause_cb, &c);
    if (!buf[0]) snprintf(buf, cap, "HDF5 library error");
    return buf;
}

/* Ends a call made under quiet_on(): closes the n ids that are open (datasets, attributes,
 * dataspaces, datatypes, property lists; invalid ones are skipped), restores the error printing
 * and returns rc. */
static int h5_done(quiet_state q, int rc, size_t n, const hid_t *ids) {
    for (size_t k = 0; k < n; k++) {
        if (ids[k] < 0) continue;
        switch (H5Iget_type(ids[k])) {
        case H5I_ATTR: H5Aclose(ids[k]); break;
        case H5I_DATASPACE: H5Sclose(ids[k]); break;
        case H5I_DATATYPE: H5Tclose(ids[k]); break;
        case H5I_GENPROP_LST: H5Pclose(ids[k]); break;
        default: H5Oclose(ids[k]); /* a dataset */
        }
    }
    quiet_off(q);
    return rc;
}

/* Logs "FILE: dataset PATH: cannot WHAT (HDF5's cause)". */
static void ds_fail(const char *fname, const char *opath, const char *what) {
    char cause[512];
    log_error("%s: dataset %s: cannot %s (%s)", fname, opath, what, h5_cause(cause, sizeof cause));
}

/* Logs "FILE: attribute 'NAME' of PATH: cannot WHAT (HDF5's cause)". */
static void attr_fail(const char *fname, const char *name, const char *opath, const char *what) {
    char cause[512];
    log_error("%s: attribute '%s' of %s: cannot %s (%s)", fname, name, opath, what,
              h5_cause(cause, sizeof cause));
}

const char *h5f_name(hid_t loc, char *buf, size_t cap) {
    if (!buf || cap == 0) return "";
    quiet_state q = quiet_on();
    ssize_t k = H5Fget_name(loc, buf, cap);
    quiet_off(q);
    if (k <= 0) snprintf(buf, cap, "(unknown file)");
    return buf;
}

/* Absolute object path of `path` relative to loc, for messages. */
static const char *objpath(hid_t loc, const char *path, char *buf, size_t cap) {
    if (!path) path = "";
    if (path[0] == '/') {
        snprintf(buf, cap, "%s", path);
        return buf;
    }
    char base[512];
    ssize_t k = H5Iget_name(loc, base, sizeof base);
    if (k <= 0 || (size_t)k >= sizeof base) snprintf(base, sizeof base, "/");
    int root = strcmp(base, "/") == 0;
    if (strcmp(path, ".") == 0 || path[0] == '\0') snprintf(buf, cap, "%s", base);
    else snprintf(buf, cap, "%s/%s", root ? "" : base, path);
    return buf;
}

/* ---- existence ---- */

static int exists_impl(hid_t loc, const char *path) {
    if (!path || !path[0]) return 0;
    if (strcmp(path, ".") == 0 || strcmp(path, "/") == 0) return 1;
    char buf[1024];
    if (strlen(path) >= sizeof buf) return 0;
    strcpy(buf, path);
    /* walk every component, since H5Lexists fails on a missing intermediate group */
    for (char *p = buf + 1; *p; p++) {
        if (*p != '/') continue;
        *p = '\0';
        htri_t e = H5Lexists(loc, buf, H5P_DEFAULT);
        *p = '/';
        if (e <= 0) return 0;
    }
    if (H5Lexists(loc, buf, H5P_DEFAULT) <= 0) return 0;
    return H5Oexists_by_name(loc, buf, H5P_DEFAULT) > 0;
}

int h5f_exists(hid_t loc, const char *path) {
    quiet_state q = quiet_on();
    int r = exists_impl(loc, path);
    quiet_off(q);
    return r;
}

/* ---- datasets ---- */

static void chunk_dims(int rank, const hsize_t *dims, hsize_t *ch) {
    if (rank == 1) {
        ch[0] = dims[0] < CHUNK_TARGET ? dims[0] : CHUNK_TARGET;
        return;
    }
    if (dims[1] >= CHUNK_TARGET) {
        ch[0] = 1;
        ch[1] = CHUNK_TARGET;
    } else {
        hsize_t r = CHUNK_TARGET / dims[1];
        ch[0] = dims[0] < r ? dims[0] : r;
        ch[1] = dims[1];
    }
}

static const char *class_name(H5T_class_t c) {
    switch (c) {
    case H5T_INTEGER: return "integer";
    case H5T_FLOAT: return "float";
    case H5T_STRING: return "string";
    case H5T_COMPOUND: return "compound";
    case H5T_ENUM: return "enum";
    case H5T_ARRAY: return "array";
    default: return "other";
    }
}

static int write_ds(hid_t loc, const char *path, hid_t ftype, hid_t mtype, const void *data,
                    int rank, const hsize_t *dims) {
    quiet_state q = quiet_on();
    char fname[1024], opath[1024];
    int rc = -1;
    hid_t space = H5I_INVALID_HID, lcpl = H5I_INVALID_HID, dcpl = H5I_INVALID_HID,
          ds = H5I_INVALID_HID;
    h5f_name(loc, fname, sizeof fname);
    objpath(loc, path, opath, sizeof opath);

    if (!path || !path[0]) {
        log_error("%s: dataset: empty name", fname);
        goto out;
    }
    hsize_t n = 1;
    for (int i = 0; i < rank; i++) n *= dims[i];
    if (n > 0 && !data) {
        log_error("%s: dataset %s: no data given for %llu elements", fname, opath,
                  (unsigned long long)n);
        goto out;
    }
    if (exists_impl(loc, path)) {
        log_error("%s: dataset %s: already exists", fname, opath);
        goto out;
    }
    space = H5Screate_simple(rank, dims, NULL);
    lcpl = H5Pcreate(H5P_LINK_CREATE);
    dcpl = H5Pcreate(H5P_DATASET_CREATE);
    if (space < 0 || lcpl < 0 || dcpl < 0 || H5Pset_create_intermediate_group(lcpl, 1) < 0) {
        ds_fail(fname, opath, "set up");
        goto out;
    }
    if (n > CHUNK_MIN_ELEMS && deflate_level > 0) {
        hsize_t ch[2];
        chunk_dims(rank, dims, ch);
        if (H5Pset_chunk(dcpl, rank, ch) < 0 || H5Pset_shuffle(dcpl) < 0 ||
            H5Pset_deflate(dcpl, (unsigned)deflate_level) < 0) {
            ds_fail(fname, opath, "set chunking/compression");
            goto out;
        }
    }
    ds = H5Dcreate2(loc, path, ftype, space, lcpl, dcpl, H5P_DEFAULT);
    if (ds < 0) {
        ds_fail(fname, opath, "create");
        goto out;
    }
    if (n > 0 && H5Dwrite(ds, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) {
        ds_fail(fname, opath, "write");
        goto out;
    }
    rc = 0;
out:
    return h5_done(q, rc, 4, (hid_t[]){ds, dcpl, lcpl, space});
}

int h5f_write_f64(hid_t loc, const char *path, const double *data, size_t n) {
    hsize_t d[1] = {n};
    return write_ds(loc, path, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, data, 1, d);
}

int h5f_write_f32(hid_t loc, const char *path, const float *data, size_t n) {
    hsize_t d[1] = {n};
    return write_ds(loc, path, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, data, 1, d);
}

int h5f_write_i32(hid_t loc, const char *path, const int32_t *data, size_t n) {
    hsize_t d[1] = {n};
    return write_ds(loc, path, H5T_STD_I32LE, H5T_NATIVE_INT32, data, 1, d);
}

int h5f_write_u8(hid_t loc, const char *path, const uint8_t *data, size_t n) {
    hsize_t d[1] = {n};
    return write_ds(loc, path, H5T_STD_U8LE, H5T_NATIVE_UINT8, data, 1, d);
}

int h5f_write_f64_2d(hid_t loc, const char *path, const double *data, size_t rows, size_t cols) {
    hsize_t d[2] = {rows, cols};
    return write_ds(loc, path, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, data, 2, d);
}

int h5f_write_i32_2d(hid_t loc, const char *path, const int32_t *data, size_t rows, size_t cols) {
    hsize_t d[2] = {rows, cols};
    return write_ds(loc, path, H5T_STD_I32LE, H5T_NATIVE_INT32, data, 2, d);
}

/* Reads a whole dataset of the given rank into a malloc'ed buffer (at least one element long,
 * so *data is never NULL on success). `allow_float`: float data is accepted (for double reads). */
static int read_ds(hid_t loc, const char *path, hid_t mtype, int allow_float, size_t esize, int rank,
                   void **data, hsize_t *dims) {
    quiet_state q = quiet_on();
    char fname[1024], opath[1024];
    int rc = -1;
    hid_t ds = H5I_INVALID_HID, type = H5I_INVALID_HID, space = H5I_INVALID_HID;
    void *buf = NULL;
    *data = NULL;
    h5f_name(loc, fname, sizeof fname);
    objpath(loc, path, opath, sizeof opath);

    if (!exists_impl(loc, path)) {
        log_error("%s: dataset %s: not found", fname, opath);
        goto out;
    }
    ds = H5Oopen(loc, path, H5P_DEFAULT);
    if (ds < 0) {
        ds_fail(fname, opath, "open");
        goto out;
    }
    if (H5Iget_type(ds) != H5I_DATASET) {
        log_error("%s: dataset %s: is not a dataset", fname, opath);
        goto out;
    }
    type = H5Dget_type(ds);
    H5T_class_t cls = type >= 0 ? H5Tget_class(type) : H5T_NO_CLASS;
    if (!(cls == H5T_INTEGER || (allow_float && cls == H5T_FLOAT))) {
        log_error("%s: dataset %s: expected %s data, found %s data", fname, opath,
                  allow_float ? "numeric" : "integer", class_name(cls));
        goto out;
    }
    space = H5Dget_space(ds);
    int r = space >= 0 ? H5Sget_simple_extent_ndims(space) : -1;
    if (r != rank) {
        log_error("%s: dataset %s: expected rank %d, found rank %d", fname, opath, rank, r);
        goto out;
    }
    if (H5Sget_simple_extent_dims(space, dims, NULL) < 0) {
        ds_fail(fname, opath, "get size");
        goto out;
    }
    size_t total = 1;
    for (int i = 0; i < rank; i++) {
        if (dims[i] != 0 && total > SIZE_MAX / esize / dims[i]) {
            log_error("%s: dataset %s: too large for memory", fname, opath);
            goto out;
        }
        total *= (size_t)dims[i];
    }
    buf = malloc((total ? total : 1) * esize);
    if (!buf) {
        log_error("%s: dataset %s: out of memory for %zu elements", fname, opath, total);
        goto out;
    }
    if (total > 0 && H5Dread(ds, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0) {
        ds_fail(fname, opath, "read");
        goto out;
    }
    *data = buf;
    buf = NULL;
    rc = 0;
out:
    free(buf);
    return h5_done(q, rc, 3, (hid_t[]){space, type, ds});
}

int h5f_read_f64(hid_t loc, const char *path, double **data, size_t *n) {
    hsize_t d[1];
    if (read_ds(loc, path, H5T_NATIVE_DOUBLE, 1, sizeof **data, 1, (void **)data, d) < 0) return -1;
    *n = (size_t)d[0];
    return 0;
}

int h5f_read_i32(hid_t loc, const char *path, int32_t **data, size_t *n) {
    hsize_t d[1];
    if (read_ds(loc, path, H5T_NATIVE_INT32, 0, sizeof **data, 1, (void **)data, d) < 0) return -1;
    *n = (size_t)d[0];
    return 0;
}

int h5f_read_u8(hid_t loc, const char *path, uint8_t **data, size_t *n) {
    hsize_t d[1];
    if (read_ds(loc, path, H5T_NATIVE_UINT8, 0, sizeof **data, 1, (void **)data, d) < 0) return -1;
    *n = (size_t)d[0];
    return 0;
}

int h5f_read_f64_2d(hid_t loc, const char *path, double **data, size_t *rows, size_t *cols) {
    hsize_t d[2];
    if (read_ds(loc, path, H5T_NATIVE_DOUBLE, 1, sizeof **data, 2, (void **)data, d) < 0) return -1;
    *rows = (size_t)d[0];
    *cols = (size_t)d[1];
    return 0;
}

int h5f_read_i32_2d(hid_t loc, const char *path, int32_t **data, size_t *rows, size_t *cols) {
    hsize_t d[2];
    if (read_ds(loc, path, H5T_NATIVE_INT32, 0, sizeof **data, 2, (void **)data, d) < 0) return -1;
    *rows = (size_t)d[0];
    *cols = (size_t)d[1];
    return 0;
}

/* ---- attributes ---- */

static int attr_write(hid_t loc, const char *obj, const char *name, hid_t ftype, hid_t mtype,
                      const void *v, size_t n) {
    quiet_state q = quiet_on();
    char fname[1024], opath[1024];
    int rc = -1;
    hid_t space = H5I_INVALID_HID, a = H5I_INVALID_HID;
    if (!obj) obj = ".";
    h5f_name(loc, fname, sizeof fname);
    objpath(loc, obj, opath, sizeof opath);

    if (!name || !name[0] || !v || n == 0) {
        log_error("%s: attribute '%s' of %s: no name or no value", fname, name ? name : "", opath);
        goto out;
    }
    if (!exists_impl(loc, obj)) {
        log_error("%s: attribute '%s' of %s: object not found", fname, name, opath);
        goto out;
    }
    if (H5Aexists_by_name(loc, obj, name, H5P_DEFAULT) > 0 &&
        H5Adelete_by_name(loc, obj, name, H5P_DEFAULT) < 0) {
        attr_fail(fname, name, opath, "replace");
        goto out;
    }
    if (n == 1) {
        space = H5Screate(H5S_SCALAR);
    } else {
        hsize_t d = n;
        space = H5Screate_simple(1, &d, NULL);
    }
    a = space >= 0 ? H5Acreate_by_name(loc, obj, name, ftype, space, H5P_DEFAULT, H5P_DEFAULT,
                                       H5P_DEFAULT)
                   : H5I_INVALID_HID;
    if (a < 0) {
        attr_fail(fname, name, opath, "create");
        goto out;
    }
    if (H5Awrite(a, mtype, v) < 0) {
        attr_fail(fname, name, opath, "write");
        goto out;
    }
    rc = 0;
out:
    return h5_done(q, rc, 2, (hid_t[]){a, space});
}

int h5f_attr_set_f64(hid_t loc, const char *obj, const char *name, const double *v, size_t n) {
    return attr_write(loc, obj, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, v, n);
}

int h5f_attr_set_i64(hid_t loc, const char *obj, const char *name, const int64_t *v, size_t n) {
    return attr_write(loc, obj, name, H5T_STD_I64LE, H5T_NATIVE_INT64, v, n);
}

/* Strings are scalar variable-length UTF-8 (h5py reads them as str). */
int h5f_attr_set_str(hid_t loc, const char *obj, const char *name, const char *s) {
    quiet_state q = quiet_on();
    hid_t t = H5Tcopy(H5T_C_S1);
    int rc = -1;
    if (t >= 0 && H5Tset_size(t, H5T_VARIABLE) >= 0 && H5Tset_cset(t, H5T_CSET_UTF8) >= 0) {
        const char *p = s ? s : "";
        rc = attr_write(loc, obj, name, t, t, &p, 1);
    } else {
        char fname[1024];
        log_error("%s: attribute '%s': cannot make string type", h5f_name(loc, fname, sizeof fname),
                  name ? name : "");
    }
    if (t >= 0) H5Tclose(t);
    quiet_off(q);
    return rc;
}

/* Opens attribute `name` of `obj`; on failure logs and returns H5I_INVALID_HID. */
static hid_t attr_open(hid_t loc, const char *obj, const char *name, const char *fname,
                       const char *opath) {
    if (!name || !exists_impl(loc, obj)) {
        log_error("%s: attribute '%s' of %s: object not found", fname, name ? name : "", opath);
        return H5I_INVALID_HID;
    }
    if (H5Aexists_by_name(loc, obj, name, H5P_DEFAULT) <= 0) {
        log_error("%s: attribute '%s' of %s: not found", fname, name, opath);
        return H5I_INVALID_HID;
    }
    hid_t a = H5Aopen_by_name(loc, obj, name, H5P_DEFAULT, H5P_DEFAULT);
    if (a < 0) attr_fail(fname, name, opath, "open");
    return a;
}

static int attr_read_num(hid_t loc, const char *obj, const char *name, hid_t mtype, int allow_float,
                         void *v, size_t n) {
    quiet_state q = quiet_on();
    char fname[1024], opath[1024];
    int rc = -1;
    hid_t a = H5I_INVALID_HID, type = H5I_INVALID_HID, space = H5I_INVALID_HID;
    if (!obj) obj = ".";
    h5f_name(loc, fname, sizeof fname);
    objpath(loc, obj, opath, sizeof opath);
    a = attr_open(loc, obj, name, fname, opath);
    if (a < 0) goto out;
    type = H5Aget_type(a);
    H5T_class_t cls = type >= 0 ? H5Tget_class(type) : H5T_NO_CLASS;
    if (!(cls == H5T_INTEGER || (allow_float && cls == H5T_FLOAT))) {
        log_error("%s: attribute '%s' of %s: expected %s value, found %s", fname, name, opath,
                  allow_float ? "a numeric" : "an integer", class_name(cls));
        goto out;
    }
    space = H5Aget_space(a);
    hssize_t np = space >= 0 ? H5Sget_simple_extent_npoints(space) : -1;
    if (np != (hssize_t)n) {
        log_error("%s: attribute '%s' of %s: expected %zu value(s), found %lld", fname, name, opath,
                  n, (long long)np);
        goto out;
    }
    if (H5Aread(a, mtype, v) < 0) {
        attr_fail(fname, name, opath, "read");
        goto out;
    }
    rc = 0;
out:
    return h5_done(q, rc, 3, (hid_t[]){space, type, a});
}

int h5f_attr_get_f64(hid_t loc, const char *obj, const char *name, double *v, size_t n) {
    return attr_read_num(loc, obj, name, H5T_NATIVE_DOUBLE, 1, v, n);
}

int h5f_attr_get_i64(hid_t loc, const char *obj, const char *name, int64_t *v, size_t n) {
    return attr_read_num(loc, obj, name, H5T_NATIVE_INT64, 0, v, n);
}

/* Reads a variable-length or fixed-length string attribute. */
int h5f_attr_get_str(hid_t loc, const char *obj, const char *name, char **s) {
    quiet_state q = quiet_on();
    char fname[1024], opath[1024];
    int rc = -1;
    hid_t a = H5I_INVALID_HID, type = H5I_INVALID_HID, mt = H5I_INVALID_HID,
          space = H5I_INVALID_HID;
    *s = NULL;
    if (!obj) obj = ".";
    h5f_name(loc, fname, sizeof fname);
    objpath(loc, obj, opath, sizeof opath);
    a = attr_open(loc, obj, name, fname, opath);
    if (a < 0) goto out;
    type = H5Aget_type(a);
    space = H5Aget_space(a);
    if (type < 0 || H5Tget_class(type) != H5T_STRING) {
        log_error("%s: attribute '%s' of %s: expected a string, found %s", fname, name, opath,
                  class_name(type < 0 ? H5T_NO_CLASS : H5Tget_class(type)));
        goto out;
    }
    if (space < 0 || H5Sget_simple_extent_npoints(space) != 1) {
        log_error("%s: attribute '%s' of %s: expected one string", fname, name, opath);
        goto out;
    }
    mt = H5Tcopy(H5T_C_S1);
    if (H5Tis_variable_str(type) > 0) {
        char *p = NULL;
        if (mt < 0 || H5Tset_size(mt, H5T_VARIABLE) < 0 || H5Tset_cset(mt, H5Tget_cset(type)) < 0 ||
            H5Aread(a, mt, &p) < 0) {
            attr_fail(fname, name, opath, "read");
            goto out;
        }
        *s = strdup(p ? p : "");
        if (p) H5free_memory(p);
    } else {
        size_t len = H5Tget_size(type);
        char *buf = malloc(len + 1);
        if (!buf || mt < 0 || H5Tset_size(mt, len + 1) < 0 ||
            H5Tset_strpad(mt, H5T_STR_NULLTERM) < 0 || H5Tset_cset(mt, H5Tget_cset(type)) < 0 ||
            H5Aread(a, mt, buf) < 0) {
            attr_fail(fname, name, opath, "read");
            free(buf);
            goto out;
        }
        buf[len] = '\0';
        *s = buf;
    }
    if (!*s) {
        log_error("%s: attribute '%s' of %s: out of memory", fname, name, opath);
        goto out;
    }
    rc = 0;
out:
    return h5_done(q, rc, 4, (hid_t[]){mt, space, type, a});
}

/* ---- files ---- */

/* HDF5's own exit handler closes the files still open, and a file whose close failed (a full
 * disk) stays open with a cache it cannot flush: the handler then crashes in H5F__close_cb or
 * loops ("infinite loop closing library"). Every spate file is closed or aborted explicitly
 * (h5f_commit, h5f_abort, h5f_close), so the handler has nothing to do but that: it is turned
 * off before main, ahead of any other HDF5 call. */
__attribute__((constructor)) static void h5f_no_exit_handler(void) { H5dont_atexit(); }

/* File access: closing the file also closes objects left open, so commit really finishes it. */
static hid_t strong_fapl(void) {
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    if (fapl >= 0) H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG);
    return fapl;
}

int h5f_create(h5f_writer *w, const char *path, const char *kind, int version,
               const h5f_meta *meta) {
    quiet_state q = quiet_on();
    char cause[512];
    int rc = -1;
    w->file = H5I_INVALID_HID;
    w->path[0] = w->tmp[0] = '\0';
    if (!path || !path[0] || !kind || !kind[0]) {
        log_error("%s: cannot create: no path or no kind given", path ? path : "(null)");
        goto out;
    }
    if (strlen(path) >= sizeof w->path) {
        log_error("%s: cannot create: path longer than %zu characters", path, sizeof w->path - 1);
        goto out;
    }
    strcpy(w->path, path);
    snprintf(w->tmp, sizeof w->tmp, "%s.tmp", path);

    /* plain open first, for a clear errno message (missing directory, permissions) */
    int fd = open(w->tmp, O_WRONLY | O_CREAT | O_TRUNC, 0666);
    if (fd < 0) {
        log_error("%s: cannot create: %s", w->tmp, strerror(errno));
        w->tmp[0] = '\0';
        goto out;
    }
    close(fd);
    hid_t fapl = strong_fapl();
    w->file = H5Fcreate(w->tmp, H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
    if (w->file < 0) h5_cause(cause, sizeof cause);
    if (fapl >= 0) H5Pclose(fapl);
    if (w->file < 0) {
        log_error("%s: cannot create HDF5 file (%s)", w->tmp, cause);
        goto fail;
    }

    char created_by[128];
    snprintf(created_by, sizeof created_by, "%s %s", log_stage(), SPATE_VERSION);
    int64_t v = version;
    double origin[3] = {0, 0, 0};
    if (meta) memcpy(origin, meta->origin, sizeof origin);
    const char *crs = meta && meta->crs_wkt ? meta->crs_wkt : "";
    const char *inputs = meta && meta->inputs ? meta->inputs : "";
    if (h5f_attr_set_str(w->file, ".", "spate_kind", kind) < 0 ||
        h5f_attr_set_i64(w->file, ".", "schema_version", &v, 1) < 0 ||
        h5f_attr_set_str(w->file, ".", "created_by", created_by) < 0 ||
        h5f_attr_set_str(w->file, ".", "crs_wkt", crs) < 0 ||
        h5f_attr_set_f64(w->file, ".", "origin", origin, 3) < 0 ||
        h5f_attr_set_str(w->file, ".", "inputs", inputs) < 0)
        goto fail;
    rc = 0;
    goto out;
fail:
    if (w->file >= 0) H5Fclose(w->file);
    w->file = H5I_INVALID_HID;
    unlink(w->tmp);
    w->tmp[0] = '\0';
out:
    quiet_off(q);
    return rc;
}

int h5f_commit(h5f_writer *w) {
    quiet_state q = quiet_on();
    char cause[512];
    int rc = -1;
    if (!w->tmp[0] || H5Iis_valid(w->file) <= 0) {
        log_error("%s: commit: file is not open for writing", w->path[0] ? w->path : "(unnamed)");
        goto out;
    }
    herr_t e = H5Fclose(w->file);
    w->file = H5I_INVALID_HID;
    if (e < 0) {
        log_error("%s: cannot close (%s); %s not written", w->tmp, h5_cause(cause, sizeof cause),
                  w->path);
        goto fail;
    }
    /* data on disk before the name: a crash never leaves a half file under the real name */
    int fd = open(w->tmp, O_RDONLY);
    if (fd < 0 || fsync(fd) < 0) {
        log_error("%s: cannot sync: %s; %s not written", w->tmp, strerror(errno), w->path);
        if (fd >= 0) close(fd);
        goto fail;
    }
    close(fd);
    if (rename(w->tmp, w->path) < 0) {
        log_error("%s: cannot rename %s over it: %s", w->path, w->tmp, strerror(errno));
        goto fail;
    }
    w->tmp[0] = '\0';
    rc = 0;
    goto out;
fail:
    unlink(w->tmp);
    w->tmp[0] = '\0';
out:
    quiet_off(q);
    return rc;
}

void h5f_abort(h5f_writer *w) {
    quiet_state q = quiet_on();
    if (H5Iis_valid(w->file) > 0) H5Fclose(w->file);
    w->file = H5I_INVALID_HID;
    if (w->tmp[0]) unlink(w->tmp);
    w->tmp[0] = '\0';
    quiet_off(q);
}

hid_t h5f_open(const char *path, const char *kind, int version) {
    quiet_state q = quiet_on();
    char cause[512];
    hid_t f = H5I_INVALID_HID;
    char *found = NULL;
    if (!path || !kind) {
        log_error("%s: cannot open: no path or no kind given", path ? path : "(null)");
        goto out;
    }
    int fd = open(path, O_RDONLY);
    if (fd < 0) {
        log_error("%s: cannot open: %s", path, strerror(errno));
        goto out;
    }
    struct stat st;
    int isdir = fstat(fd, &st) == 0 && S_ISDIR(st.st_mode);
    close(fd);
    if (isdir) {
        log_error("%s: cannot open: %s", path, strerror(EISDIR));
        goto out;
    }
    if (H5Fis_hdf5(path) <= 0) {
        log_error("%s: not an HDF5 file", path);
        goto out;
    }
    hid_t fapl = strong_fapl();
    f = H5Fopen(path, H5F_ACC_RDONLY, fapl);
    if (f < 0) h5_cause(cause, sizeof cause);
    if (fapl >= 0) H5Pclose(fapl);
    if (f < 0) {
        log_error("%s: cannot open HDF5 file (%s)", path, cause);
        goto out;
    }
    if (H5Aexists(f, "spate_kind") <= 0) {
        log_error("%s: expected a '%s' file (schema %d), found an HDF5 file without the spate_kind "
                  "root attribute (not written by spate)", path, kind, version);
        goto fail;
    }
    if (h5f_attr_get_str(f, ".", "spate_kind", &found) < 0) goto fail;
    if (H5Aexists(f, "schema_version") <= 0) {
        log_error("%s: expected a '%s' file (schema %d), found kind '%s' without the "
                  "schema_version root attribute", path, kind, version, found);
        goto fail;
    }
    int64_t fv = 0;
    if (h5f_attr_get_i64(f, ".", "schema_version", &fv, 1) < 0) goto fail;
    if (strcmp(found, kind) != 0 || fv != version) {
        log_error("%s: expected a '%s' file (schema %d), found kind '%s' (schema %" PRId64 ")", path,
                  kind, version, found, fv);
        goto fail;
    }
    goto out;
fail:
    H5Fclose(f);
    f = H5I_INVALID_HID;
out:
    free(found);
    quiet_off(q);
    return f;
}

void h5f_close(hid_t file) {
    quiet_state q = quiet_on();
    if (H5Iis_valid(file) > 0) H5Fclose(file);
    quiet_off(q);
}

int h5f_input_line(char *buf, size_t cap, const char *name, const char *path) {
    if (!buf || cap == 0 || !name || !path) {
        log_error("%s: input line: no buffer, name or path given", path ? path : "(null)");
        return -1;
    }
    size_t len = strnlen(buf, cap);
    if (len == cap) {
        log_error("%s: input line: buffer is not a terminated string", path);
        return -1;
    }
    FILE *f = fopen(path, "rb");
    if (!f) {
        log_error("%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    uint64_t h = UINT64_C(0xcbf29ce484222325); /* FNV-1a 64-bit offset basis */
    unsigned char chunk[65536];
    size_t k;
    while ((k = fread(chunk, 1, sizeof chunk, f)) > 0)
        for (size_t i = 0; i < k; i++) {
            h ^= chunk[i];
            h *= UINT64_C(0x100000001b3);
        }
    int err = ferror(f);
    fclose(f);
    if (err) {
        log_error("%s: cannot read: %s", path, strerror(errno ? errno : EIO));
        return -1;
    }
    int w = snprintf(buf + len, cap - len, "%s sha=%016" PRIx64 "\n", name, h);
    if (w < 0 || (size_t)w >= cap - len) {
        buf[len] = '\0';
        log_error("%s: input line for '%s' does not fit (buffer of %zu bytes)", path, name, cap);
        return -1;
    }
    return 0;
}
