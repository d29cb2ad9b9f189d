/* scene: layers and water bodies of scene.h5 (see scene.h and docs/file-formats.md). */
#include "scene.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "log.h"

int scene_alloc_layers(scene_t *s) {
    size_t n = s->t.nx * s->t.ny;
    s->level = malloc((n ? n : 1) * sizeof *s->level);
    s->body = malloc((n ? n : 1) * sizeof *s->body);
    s->dam = calloc(n ? n : 1, sizeof *s->dam);
    if (!s->level || !s->body || !s->dam) {
        free(s->level);
        free(s->body);
        free(s->dam);
        s->level = NULL;
        s->body = NULL;
        s->dam = NULL;
        log_error("out of memory for %zu x %zu scene layers", s->t.nx, s->t.ny);
        return -1;
    }
    for (size_t i = 0; i < n; i++) {
        s->level[i] = NAN;
        s->body[i] = -1;
    }
    return 0;
}

void scene_free(scene_t *s) {
    ter_free(&s->t);
    free(s->level);
    free(s->body);
    free(s->dam);
    free(s->bodies);
    memset(s, 0, sizeof *s);
}

/* h5f has no uint8 2D writer: the dam mask is written here with the same storage rules
 * (chunked whole rows, shuffle, deflate 4 above 1024 elements). */
static int write_u8_2d(hid_t loc, const char *path, const uint8_t *data, size_t rows,
                       size_t cols) {
    char fname[1024];
    hsize_t d[2] = {rows, cols};
    int rc = -1;
    hid_t space = H5Screate_simple(2, d, NULL);
    hid_t lcpl = H5Pcreate(H5P_LINK_CREATE), dcpl = H5Pcreate(H5P_DATASET_CREATE);
    hid_t ds = H5I_INVALID_HID;
    if (space < 0 || lcpl < 0 || dcpl < 0 || H5Pset_create_intermediate_group(lcpl, 1) < 0)
        goto out;
    if (rows * cols > 1024 && cols > 0) {
        hsize_t ch[2] = {rows, cols};
        if (cols >= 65536) ch[0] = 1, ch[1] = 65536;
        else if (rows > 65536 / cols) ch[0] = 65536 / cols;
        if (H5Pset_chunk(dcpl, 2, ch) < 0 || H5Pset_shuffle(dcpl) < 0 || H5Pset_deflate(dcpl, 4) < 0)
            goto out;
    }
    ds = H5Dcreate2(loc, path, H5T_STD_U8LE, space, lcpl, dcpl, H5P_DEFAULT);
    if (ds < 0) goto out;
    if (rows * cols > 0 && H5Dwrite(ds, H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
        goto out;
    rc = 0;
out:
    if (rc < 0) log_error("%s: dataset /%s: cannot write", h5f_name(loc, fname, sizeof fname), path);
    if (ds >= 0) H5Dclose(ds);
    if (dcpl >= 0) H5Pclose(dcpl);
    if (lcpl >= 0) H5Pclose(lcpl);
    if (space >= 0) H5Sclose(space);
    return rc;
}

/* The body names joined one per line (malloc'ed), or NULL when out of memory. */
static char *join_names(const scene_t *s) {
    size_t len = 1;
    for (size_t i = 0; i < s->nbodies; i++) len += strnlen(s->bodies[i].name, SCENE_NAME_MAX) + 1;
    char *buf = malloc(len), *p = buf;
    if (!buf) return NULL;
    for (size_t i = 0; i < s->nbodies; i++) {
        size_t k = strnlen(s->bodies[i].name, SCENE_NAME_MAX);
        memcpy(p, s->bodies[i].name, k);
        p += k;
        *p++ = '\n';
    }
    *p = 0;
    return buf;
}

static int write_bodies(hid_t f, const scene_t *s) {
    size_t n = s->nbodies;
    double *v = malloc((n ? n : 1) * 3 * sizeof *v);
    int32_t *cells = malloc((n ? n : 1) * sizeof *cells);
    char *names = join_names(s);
    int rc = -1;
    if (!v || !cells || !names) {
        log_error("out of memory for %zu water bodies", n);
        goto out;
    }
    for (size_t i = 0; i < n; i++) {
        v[i] = s->bodies[i].level;
        v[n + i] = s->bodies[i].volume;
        v[2 * n + i] = s->bodies[i].area;
        cells[i] = s->bodies[i].cells;
    }
    if (h5f_write_f64(f, "bodies/level", v, n) < 0 ||
        h5f_write_f64(f, "bodies/volume", v + n, n) < 0 ||
        h5f_write_f64(f, "bodies/area", v + 2 * n, n) < 0 ||
        h5f_write_i32(f, "bodies/cells", cells, n) < 0 ||
        h5f_attr_set_str(f, "bodies", "names", names) < 0)
        goto out;
    rc = 0;
out:
    free(v);
    free(cells);
    free(names);
    return rc;
}

int scene_write_file(const char *path, const scene_t *s, const char *inputs) {
    h5f_meta meta = {.crs_wkt = s->t.crs_wkt, .inputs = inputs};
    memcpy(meta.origin, s->t.origin, sizeof meta.origin);
    h5f_writer w;
    if (h5f_create(&w, path, "scene", SCENE_SCHEMA_VERSION, &meta) < 0) return -1;
    size_t ny = s->t.ny, nx = s->t.nx;
    if (ter_write_group(w.file, "terrain", &s->t) < 0 ||
        h5f_write_f64_2d(w.file, "scene/level", s->level, ny, nx) < 0 ||
        h5f_write_i32_2d(w.file, "scene/body", s->body, ny, nx) < 0 ||
        write_u8_2d(w.file, "scene/dam", s->dam, ny, nx) < 0 || write_bodies(w.file, s) < 0) {
        h5f_abort(&w);
        return -1;
    }
    return h5f_commit(&w);
}

/* Reads one ny x nx layer of the scene group and checks its shape. Integer layers come through
 * the int32 reader (which converts the uint8 dam mask). */
static int read_layer(hid_t f, const char *fname, const char *name, int isint, const ter_grid *t,
                      void **out) {
    size_t rows = 0, cols = 0;
    int e = isint ? h5f_read_i32_2d(f, name, (int32_t **)out, &rows, &cols)
                  : h5f_read_f64_2d(f, name, (double **)out, &rows, &cols);
    if (e < 0) return -1;
    if (rows != t->ny || cols != t->nx) {
        log_error("%s: dataset /%s: shape %zu x %zu differs from the terrain's %zu x %zu", fname,
                  name, rows, cols, t->ny, t->nx);
        free(*out);
        *out = NULL;
        return -1;
    }
    return 0;
}

static int read_bodies(hid_t f, const char *fname, scene_t *s) {
    double *lv = NULL, *vol = NULL, *area = NULL;
    int32_t *cells = NULL;
    char *names = NULL;
    size_t n = 0, n1, n2, n3;
    int rc = -1;
    if (h5f_read_f64(f, "bodies/level", &lv, &n) < 0 || h5f_read_f64(f, "bodies/volume", &vol, &n1) < 0 ||
        h5f_read_f64(f, "bodies/area", &area, &n2) < 0 ||
        h5f_read_i32(f, "bodies/cells", &cells, &n3) < 0 ||
        h5f_attr_get_str(f, "bodies", "names", &names) < 0)
        goto out;
    if (n1 != n || n2 != n || n3 != n) {
        log_error("%s: group /bodies: datasets level, volume, area, cells differ in length", fname);
        goto out;
    }
    s->bodies = calloc(n ? n : 1, sizeof *s->bodies);
    if (!s->bodies) {
        log_error("%s: out of memory for %zu water bodies", fname, n);
        goto out;
    }
    const char *p = names;
    for (size_t i = 0; i < n; i++) {
        const char *e = strchr(p, '\n');
        size_t k = e ? (size_t)(e - p) : strlen(p);
        if (k >= SCENE_NAME_MAX) k = SCENE_NAME_MAX - 1;
        memcpy(s->bodies[i].name, p, k);
        s->bodies[i].level = lv[i];
        s->bodies[i].volume = vol[i];
        s->bodies[i].area = area[i];
        s->bodies[i].cells = cells[i];
        p = e ? e + 1 : p + strlen(p);
    }
    s->nbodies = n;
    rc = 0;
out:
    free(lv);
    free(vol);
    free(area);
    free(cells);
    free(names);
    return rc;
}

/* Checks the per-cell layers against the body table. */
static int check_layers(const char *fname, const scene_t *s) {
    size_t n = s->t.nx * s->t.ny;
    for (size_t i = 0; i < n; i++) {
        if (s->body[i] < -1 || s->body[i] >= (int32_t)s->nbodies) {
            log_error("%s: dataset /scene/body: value %d at cell %zu is not -1 or a body index "
                      "(0..%zu)", fname, (int)s->body[i], i, s->nbodies ? s->nbodies - 1 : 0);
            return -1;
        }
        if (s->dam[i] > 1) {
            log_error("%s: dataset /scene/dam: value %u at cell %zu is not 0 or 1", fname,
                      (unsigned)s->dam[i], i);
            return -1;
        }
    }
    return 0;
}

int scene_read_terrain(const char *path, ter_grid *t) {
    memset(t, 0, sizeof *t);
    hid_t f = h5f_open(path, "scene", SCENE_SCHEMA_VERSION);
    if (f < 0) return -1;
    int rc = ter_read_group(f, path, "terrain", t);
    h5f_close(f);
    return rc;
}

int scene_read_file(const char *path, scene_t *s) {
    memset(s, 0, sizeof *s);
    hid_t f = h5f_open(path, "scene", SCENE_SCHEMA_VERSION);
    if (f < 0) return -1;
    int32_t *dam = NULL;
    int rc = -1;
    if (ter_read_group(f, path, "terrain", &s->t) < 0 ||
        read_layer(f, path, "scene/level", 0, &s->t, (void **)&s->level) < 0 ||
        read_layer(f, path, "scene/body", 1, &s->t, (void **)&s->body) < 0 ||
        read_layer(f, path, "scene/dam", 1, &s->t, (void **)&dam) < 0 || read_bodies(f, path, s) < 0)
        goto out;
    size_t n = s->t.nx * s->t.ny;
    s->dam = malloc(n ? n : 1);
    if (!s->dam) {
        log_error("%s: out of memory for the dam mask", path);
        goto out;
    }
    for (size_t i = 0; i < n; i++) s->dam[i] = (uint8_t)(dam[i] < 0 || dam[i] > 255 ? 255 : dam[i]);
    if (check_layers(path, s) < 0) goto out;
    rc = 0;
out:
    free(dam);
    h5f_close(f);
    if (rc < 0) scene_free(s);
    return rc;
}
