/* h5f: typed HDF5 product files with provenance and atomic writes.
 *
 * Every spate file carries root attributes: spate_kind (string), schema_version (int),
 * created_by (string, "spate-<stage> <version>"), crs_wkt (string, "" for lab cases),
 * origin (double[3], local origin subtracted from map coordinates) and inputs (string,
 * one "name sha=<hex>" line per input file the product was made from).
 *
 * Writing: h5f_create() opens "<path>.tmp"; h5f_commit() closes it and renames it over <path>;
 * h5f_abort() closes and deletes the tmp file, so <path> is never half written.
 * Reading: h5f_open() checks kind and version and fails with a message naming the file, the
 * expected and the found kind/version. All functions return 0 / a valid hid_t on success and
 * -1 / H5I_INVALID_HID after log_error() naming file and dataset on failure. */
#ifndef SPATE_H5F_H
#define SPATE_H5F_H

#include <hdf5.h>
#include <stddef.h>
#include <stdint.h>

#define SPATE_VERSION "0.1.0"

/* Datasets of more than 1024 elements are written chunked, shuffled and deflated at a zlib
 * level that is one setting of the process: H5F_DEFLATE_DEFAULT unless a stage changes it with
 * h5f_set_deflate() (0 = stored uncompressed and unchunked; levels are clamped to 0..9). It
 * applies to datasets created after the call. Readers need no setting. */
#define H5F_DEFLATE_DEFAULT 4
void h5f_set_deflate(int level);
int h5f_deflate(void);

typedef struct {
    hid_t file;          /* open HDF5 file (the tmp file while writing) */
    char path[1024];     /* final path */
    char tmp[1040];      /* "<path>.tmp" */
} h5f_writer;

typedef struct {
    const char *crs_wkt;     /* NULL = "" */
    double origin[3];
    const char *inputs;      /* NULL = ""; see h5f_input_line() */
} h5f_meta;

int h5f_create(h5f_writer *w, const char *path, const char *kind, int version,
               const h5f_meta *meta);
int h5f_commit(h5f_writer *w);
void h5f_abort(h5f_writer *w);

/* Opens `path` read-only; kind must match and the file's schema_version must equal `version`.
 * Optionally returns the file's metadata (strings malloc'ed into *crs_wkt / *inputs if non-NULL). */
hid_t h5f_open(const char *path, const char *kind, int version);
void h5f_close(hid_t file);

/* Appends "name sha=<64-bit FNV-1a hex of the file content>\n" to buf (capacity cap).
 * Returns 0, or -1 if the file cannot be read. */
int h5f_input_line(char *buf, size_t cap, const char *name, const char *path);

/* Datasets, chunked + shuffled + deflated when larger than a few KiB. `path` is relative to loc
 * and may contain groups that are created as needed ("particles/x"). */
int h5f_write_f64(hid_t loc, const char *path, const double *data, size_t n);
int h5f_write_f32(hid_t loc, const char *path, const float *data, size_t n);
int h5f_write_i32(hid_t loc, const char *path, const int32_t *data, size_t n);
int h5f_write_u8(hid_t loc, const char *path, const uint8_t *data, size_t n);
/* 2D dataset of rows x cols */
int h5f_write_f64_2d(hid_t loc, const char *path, const double *data, size_t rows, size_t cols);
int h5f_write_i32_2d(hid_t loc, const char *path, const int32_t *data, size_t rows, size_t cols);

/* Reading: *n (and *cols for 2D) receive the sizes; data is malloc'ed into *data. A missing
 * dataset or wrong rank is an error naming file and dataset. */
int h5f_read_f64(hid_t loc, const char *path, double **data, size_t *n);
int h5f_read_i32(hid_t loc, const char *path, int32_t **data, size_t *n);
int h5f_read_u8(hid_t loc, const char *path, uint8_t **data, size_t *n);
int h5f_read_f64_2d(hid_t loc, const char *path, double **data, size_t *rows, size_t *cols);
int h5f_read_i32_2d(hid_t loc, const char *path, int32_t **data, size_t *rows, size_t *cols);
int h5f_exists(hid_t loc, const char *path);

/* Attributes on an object (path "." = loc itself). */
int h5f_attr_set_f64(hid_t loc, const char *obj, const char *name, const double *v, size_t n);
int h5f_attr_set_i64(hid_t loc, const char *obj, const char *name, const int64_t *v, size_t n);
int h5f_attr_set_str(hid_t loc, const char *obj, const char *name, const char *s);
int h5f_attr_get_f64(hid_t loc, const char *obj, const char *name, double *v, size_t n);
int h5f_attr_get_i64(hid_t loc, const char *obj, const char *name, int64_t *v, size_t n);
/* malloc'ed string into *s */
int h5f_attr_get_str(hid_t loc, const char *obj, const char *name, char **s);

/* File name of an open file, for messages. */
const char *h5f_name(hid_t loc, char *buf, size_t cap);

#endif
