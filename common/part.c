/* particles: the particle set (struct of arrays) and its /particles group (see particles.h and
 * docs/file-formats.md). */
#include "part.h"

#include <inttypes.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "log.h"

/* One entry per array of the set, for allocation and I/O in a single loop. */
enum { F_X, F_Y, F_Z, F_VX, F_VY, F_VZ, F_RHO, F_P, F_MASS, F_ID, F_KIND, F_COUNT };

static const char *const field_name[F_COUNT] = {"x", "y", "z", "vx", "vy", "vz",
                                                "rho", "p", "mass", "id", "kind"};

static size_t field_size(int f) {
    return f == F_ID ? sizeof(int32_t) : f == F_KIND ? sizeof(uint8_t) : sizeof(double);
}

/* z and vz do not exist in 2D */
static int field_used(int dim, int f) { return dim == 3 || (f != F_Z && f != F_VZ); }

static void **field_ptr(part_set *ps, int f) {
    switch (f) {
    case F_X: return (void **)&ps->x[0];
    case F_Y: return (void **)&ps->x[1];
    case F_Z: return (void **)&ps->x[2];
    case F_VX: return (void **)&ps->v[0];
    case F_VY: return (void **)&ps->v[1];
    case F_VZ: return (void **)&ps->v[2];
    case F_RHO: return (void **)&ps->rho;
    case F_P: return (void **)&ps->p;
    case F_MASS: return (void **)&ps->mass;
    case F_ID: return (void **)&ps->id;
    default: return (void **)&ps->kind;
    }
}

int part_alloc(part_set *ps, int dim, size_t cap) {
    memset(ps, 0, sizeof *ps);
    if (dim != 2 && dim != 3) {
        log_error("particles: dimension %d: must be 2 or 3", dim);
        return -1;
    }
    if (cap > SIZE_MAX / sizeof(double)) {
        log_error("particles: capacity %zu: too large", cap);
        return -1;
    }
    ps->dim = dim;
    for (int f = 0; f < F_COUNT; f++) {
        if (!field_used(dim, f)) continue;
        void *p = calloc(cap ? cap : 1, field_size(f));
        if (!p) {
            log_error("particles: out of memory for %zu particles", cap);
            part_free(ps);
            return -1;
        }
        *field_ptr(ps, f) = p;
    }
    ps->cap = cap;
    return 0;
}

int part_reserve(part_set *ps, size_t cap) {
    if (cap <= ps->cap) return 0;
    size_t grown = ps->cap + ps->cap / 2; /* amortised growth for repeated small reserves */
    if (grown > cap) cap = grown;
    if (cap > SIZE_MAX / sizeof(double)) {
        log_error("particles: capacity %zu: too large", cap);
        return -1;
    }
    for (int f = 0; f < F_COUNT; f++) {
        if (!field_used(ps->dim, f)) continue;
        void **pp = field_ptr(ps, f);
        size_t es = field_size(f);
        /* each realloc keeps the old contents, so a failure part-way leaves ps consistent */
        char *p = realloc(*pp, cap * es);
        if (!p) {
            log_error("particles: out of memory growing to %zu particles", cap);
            return -1;
        }
        memset(p + ps->cap * es, 0, (cap - ps->cap) * es);
        *pp = p;
    }
    ps->cap = cap;
    return 0;
}

void part_move(part_set *ps, size_t to, size_t from) {
    for (int f = 0; f < F_COUNT; f++) {
        if (!field_used(ps->dim, f)) continue;
        char *p = *field_ptr(ps, f);
        size_t es = field_size(f);
        memcpy(p + to * es, p + from * es, es);
    }
}

void part_free(part_set *ps) {
    for (int f = 0; f < F_COUNT; f++) free(*field_ptr(ps, f));
    memset(ps, 0, sizeof *ps);
}

int part_write_group(hid_t file, const part_set *ps) {
    char fname[1024];
    h5f_name(file, fname, sizeof fname);
    if (ps->dim != 2 && ps->dim != 3) {
        log_error("%s: group /particles: dimension %d: must be 2 or 3", fname, ps->dim);
        return -1;
    }
    part_set *mut = (part_set *)ps; /* field_ptr only reads through it here */
    double *zeros = NULL;
    if (ps->dim == 2) {
        zeros = calloc(ps->n ? ps->n : 1, sizeof *zeros);
        if (!zeros) {
            log_error("%s: group /particles: out of memory", fname);
            return -1;
        }
    }
    int rc = -1;
    for (int f = 0; f < F_COUNT; f++) {
        char path[64];
        snprintf(path, sizeof path, "particles/%s", field_name[f]);
        const void *data = field_used(ps->dim, f) ? *field_ptr(mut, f) : zeros;
        if (ps->n > 0 && !data) {
            log_error("%s: dataset /%s: particle array is not allocated", fname, path);
            goto out;
        }
        int e;
        if (f == F_ID) e = h5f_write_i32(file, path, data, ps->n);
        else if (f == F_KIND) e = h5f_write_u8(file, path, data, ps->n);
        else e = h5f_write_f64(file, path, data, ps->n);
        if (e < 0) goto out;
    }
    int64_t dim = ps->dim, count = (int64_t)ps->n;
    if (h5f_attr_set_i64(file, "particles", "dim", &dim, 1) < 0 ||
        h5f_attr_set_f64(file, "particles", "dx", &ps->dx, 1) < 0 ||
        h5f_attr_set_f64(file, "particles", "h", &ps->h, 1) < 0 ||
        h5f_attr_set_i64(file, "particles", "count", &count, 1) < 0)
        goto out;
    rc = 0;
out:
    free(zeros);
    return rc;
}

int part_read_group(hid_t file, const char *fname, part_set *ps) {
    char nbuf[1024];
    if (!fname) fname = h5f_name(file, nbuf, sizeof nbuf);
    memset(ps, 0, sizeof *ps);
    if (!h5f_exists(file, "particles")) {
        log_error("%s: group /particles: not found", fname);
        return -1;
    }
    int64_t dim, count;
    double dx, h;
    if (h5f_attr_get_i64(file, "particles", "dim", &dim, 1) < 0 ||
        h5f_attr_get_i64(file, "particles", "count", &count, 1) < 0 ||
        h5f_attr_get_f64(file, "particles", "dx", &dx, 1) < 0 ||
        h5f_attr_get_f64(file, "particles", "h", &h, 1) < 0)
        return -1;
    if (dim != 2 && dim != 3) {
        log_error("%s: group /particles: attribute 'dim' is %" PRId64 ": must be 2 or 3", fname, dim);
        return -1;
    }
    if (count < 0) {
        log_error("%s: group /particles: attribute 'count' is %" PRId64 ": must be >= 0", fname,
                  count);
        return -1;
    }
    ps->dim = (int)dim;
    for (int f = 0; f < F_COUNT; f++) {
        if (!field_used(ps->dim, f)) continue;
        char path[64];
        snprintf(path, sizeof path, "particles/%s", field_name[f]);
        void **pp = field_ptr(ps, f);
        size_t n = 0;
        int e;
        if (f == F_ID) e = h5f_read_i32(file, path, (int32_t **)pp, &n);
        else if (f == F_KIND) e = h5f_read_u8(file, path, (uint8_t **)pp, &n);
        else e = h5f_read_f64(file, path, (double **)pp, &n);
        if (e < 0) goto fail;
        if (n != (size_t)count) {
            log_error("%s: dataset /%s: length %zu differs from /particles count %" PRId64, fname,
                      path, n, count);
            goto fail;
        }
    }
    ps->n = ps->cap = (size_t)count;
    ps->dx = dx;
    ps->h = h;
    return 0;
fail:
    part_free(ps);
    return -1;
}

/* The first particle of field f (a double array) whose value is not finite, or with positive
 * set, not > 0; n when none. */
static size_t part_first_bad(const double *a, size_t n, int positive) {
    for (size_t i = 0; i < n; i++)
        if (!isfinite(a[i]) || (positive && !(a[i] > 0))) return i;
    return n;
}

static int part_cmp_i32(const void *a, const void *b) {
    int32_t x = *(const int32_t *)a, y = *(const int32_t *)b;
    return (x > y) - (x < y);
}

int part_check(const part_set *ps, const char *fname) {
    for (int f = 0; f < F_COUNT; f++) {
        if (!field_used(ps->dim, f) || f == F_ID || f == F_KIND) continue;
        int positive = f == F_RHO || f == F_MASS;
        const double *a = *(double **)field_ptr((part_set *)ps, f);
        size_t i = part_first_bad(a, ps->n, positive);
        if (i < ps->n) {
            log_error("%s: dataset /particles/%s: particle %zu (id %d) is %.17g: must be %s", fname,
                      field_name[f], i, ps->id[i], a[i], positive ? "positive and finite" : "finite");
            return -1;
        }
    }
    for (size_t i = 0; i < ps->n; i++) {
        if (ps->kind[i] != PART_FLUID) {
            log_error("%s: dataset /particles/kind: particle %zu has kind %u: must be %d (fluid)",
                      fname, i, ps->kind[i], PART_FLUID);
            return -1;
        }
        if (ps->id[i] < 0) {
            log_error("%s: dataset /particles/id: particle %zu has id %d: must be >= 0", fname, i,
                      ps->id[i]);
            return -1;
        }
    }
    int32_t *ids = malloc((ps->n ? ps->n : 1) * sizeof *ids);
    if (!ids) {
        log_error("%s: out of memory checking %zu particle ids", fname, ps->n);
        return -1;
    }
    memcpy(ids, ps->id, ps->n * sizeof *ids);
    qsort(ids, ps->n, sizeof *ids, part_cmp_i32);
    int rc = 0;
    for (size_t k = 1; k < ps->n && !rc; k++)
        if (ids[k] == ids[k - 1]) {
            log_error("%s: dataset /particles/id: id %d is given to more than one particle", fname,
                      ids[k]);
            rc = -1;
        }
    free(ids);
    return rc;
}

int part_write_file(const char *path, const part_set *ps, const h5f_meta *meta) {
    h5f_writer w;
    if (h5f_create(&w, path, "particles", PART_SCHEMA_VERSION, meta) < 0) return -1;
    if (part_write_group(w.file, ps) < 0) {
        h5f_abort(&w);
        return -1;
    }
    return h5f_commit(&w);
}

int part_read_file(const char *path, part_set *ps) {
    memset(ps, 0, sizeof *ps);
    hid_t f = h5f_open(path, "particles", PART_SCHEMA_VERSION);
    if (f < 0) return -1;
    int rc = part_read_group(f, path, ps);
    h5f_close(f);
    return rc;
}
