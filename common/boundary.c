/* boundary: fixed frontiers as faces and their HDF5 file (see boundary.h and
 * docs/file-formats.md). */
#include "boundary.h"

#include <inttypes.h>
#include <stdlib.h>
#include <string.h>

#include "log.h"
#include "textfile.h"

#define BOUNDARY_MIN_CAP 16

void boundary_init(boundary_set *b, int dim) {
    memset(b, 0, sizeof *b);
    b->dim = dim;
}

void boundary_free(boundary_set *b) {
    int dim = b->dim;
    free(b->vert);
    free(b->face);
    free(b->slip);
    free(b->vel);
    free(b->group);
    boundary_init(b, dim);
}

/* Grows *p (rows of rowbytes bytes, *cap rows allocated) to hold at least need rows. */
static int grow(void **p, size_t *cap, size_t need, size_t rowbytes) {
    if (need <= *cap) return 0;
    size_t nc = *cap ? *cap * 2 : BOUNDARY_MIN_CAP;
    if (nc < need) nc = need;
    if (nc > SIZE_MAX / rowbytes) return -1;
    void *q = realloc(*p, nc * rowbytes);
    if (!q) return -1;
    *p = q;
    *cap = nc;
    return 0;
}

int boundary_add_vertex(boundary_set *b, double x, double y, double z) {
    if (b->nv >= INT32_MAX) {
        log_error("boundary: too many vertices");
        return -1;
    }
    if (grow((void **)&b->vert, &b->vcap, b->nv + 1, 3 * sizeof *b->vert) < 0) {
        log_error("boundary: out of memory adding vertex %zu", b->nv);
        return -1;
    }
    double *v = b->vert + 3 * b->nv;
    v[0] = x;
    v[1] = y;
    v[2] = b->dim == 2 ? 0.0 : z;
    return (int)b->nv++;
}

/* Face arrays grow together; fcap only advances once all five have the room. */
static int grow_faces(boundary_set *b, size_t need) {
    if (need <= b->fcap) return 0;
    size_t nc = b->fcap ? b->fcap * 2 : BOUNDARY_MIN_CAP;
    if (nc < need) nc = need;
    if (nc > SIZE_MAX / (4 * sizeof(int32_t) + 3 * sizeof(double))) return -1;
    void *p;
    if (!(p = realloc(b->face, nc * 4 * sizeof *b->face))) return -1;
    b->face = p;
    if (!(p = realloc(b->slip, nc * sizeof *b->slip))) return -1;
    b->slip = p;
    if (!(p = realloc(b->vel, nc * 3 * sizeof *b->vel))) return -1;
    b->vel = p;
    if (!(p = realloc(b->group, nc * sizeof *b->group))) return -1;
    b->group = p;
    b->fcap = nc;
    return 0;
}

/* Number of vertices of face row f (leading valid slots, then -1); -1 if the row is malformed. */
static int face_nvf(const int32_t *row) {
    int k = 0;
    while (k < 4 && row[k] != -1) k++;
    for (int i = k; i < 4; i++)
        if (row[i] != -1) return -1;
    return k;
}

static int nvf_ok(int dim, int k) { return dim == 2 ? k == 2 : (k == 3 || k == 4); }

int boundary_add_face(boundary_set *b, const int32_t *idx, int nvf, int slip, const double vel[3], int group) {
    if (b->dim != 2 && b->dim != 3) {
        log_error("boundary: dimension %d: must be 2 or 3", b->dim);
        return -1;
    }
    if (!idx || !nvf_ok(b->dim, nvf)) {
        log_error("boundary: face %zu: %d vertices: a %dD face needs %s", b->nf, nvf, b->dim,
                  b->dim == 2 ? "2" : "3 or 4");
        return -1;
    }
    for (int i = 0; i < nvf; i++)
        if (idx[i] < 0 || (size_t)idx[i] >= b->nv) {
            log_error("boundary: face %zu: vertex index %" PRId32 " outside [0, %zu)", b->nf, idx[i],
                      b->nv);
            return -1;
        }
    if (slip != 0 && slip != 1) {
        log_error("boundary: face %zu: slip %d: must be 0 (free) or 1 (no slip)", b->nf, slip);
        return -1;
    }
    if (b->nf >= INT32_MAX || grow_faces(b, b->nf + 1) < 0) {
        log_error("boundary: out of memory adding face %zu", b->nf);
        return -1;
    }
    int32_t *row = b->face + 4 * b->nf;
    for (int i = 0; i < 4; i++) row[i] = i < nvf ? idx[i] : -1;
    b->slip[b->nf] = (uint8_t)slip;
    for (int i = 0; i < 3; i++) b->vel[3 * b->nf + i] = vel ? vel[i] : 0.0;
    b->group[b->nf] = group;
    return (int)b->nf++;
}

/* Checks faces against vertices; `where` names the file (or "boundary") for messages. */
static int boundary_validate(const boundary_set *b, const char *where) {
    if (b->dim != 2 && b->dim != 3) {
        log_error("%s: group /boundary: dimension %d: must be 2 or 3", where, b->dim);
        return -1;
    }
    for (size_t f = 0; f < b->nf; f++) {
        const int32_t *row = b->face + 4 * f;
        int k = face_nvf(row);
        if (k < 0) {
            log_error("%s: dataset /boundary/faces: face %zu: unused slots must be -1 and come last",
                      where, f);
            return -1;
        }
        if (!nvf_ok(b->dim, k)) {
            log_error("%s: dataset /boundary/faces: face %zu has %d vertices: a %dD face needs %s",
                      where, f, k, b->dim, b->dim == 2 ? "2" : "3 or 4");
            return -1;
        }
        for (int i = 0; i < k; i++)
            if (row[i] < 0 || (size_t)row[i] >= b->nv) {
                log_error("%s: dataset /boundary/faces: face %zu: vertex index %" PRId32
                          " outside [0, %zu)", where, f, row[i], b->nv);
                return -1;
            }
        if (b->slip[f] > 1) {
            log_error("%s: dataset /boundary/slip: face %zu: value %u: must be 0 or 1", where, f,
                      (unsigned)b->slip[f]);
            return -1;
        }
    }
    return 0;
}

/* XDMF cell type codes of a Mixed topology (XDMF's own numbering) */
#define BOUNDARY_XDMF_POLYLINE 2
#define BOUNDARY_XDMF_TRIANGLE 4
#define BOUNDARY_XDMF_QUAD 5

size_t boundary_xdmf_topology_len(const boundary_set *b) {
    size_t len = 0;
    for (size_t f = 0; f < b->nf; f++) {
        int k = face_nvf(b->face + 4 * f);
        len += (b->dim == 2 ? 2 : 1) + (size_t)k; /* a polyline also gives its node count */
    }
    return len;
}

/* The faces as an XDMF Mixed topology array (*len = boundary_xdmf_topology_len entries,
 * malloc'ed): per face its cell type, for a 2D side the node count 2, then the vertex indices.
 * NULL when out of memory. */
static int32_t *boundary_xdmf_topology(const boundary_set *b, size_t *len) {
    *len = boundary_xdmf_topology_len(b);
    int32_t *t = malloc((*len ? *len : 1) * sizeof *t), *o = t;
    if (!t) return NULL;
    for (size_t f = 0; f < b->nf; f++) {
        const int32_t *row = b->face + 4 * f;
        int k = face_nvf(row);
        if (b->dim == 2) {
            *o++ = BOUNDARY_XDMF_POLYLINE;
            *o++ = 2;
        } else {
            *o++ = k == 3 ? BOUNDARY_XDMF_TRIANGLE : BOUNDARY_XDMF_QUAD;
        }
        for (int i = 0; i < k; i++) *o++ = row[i];
    }
    return t;
}

int boundary_write_file(const char *path, const boundary_set *b, const h5f_meta *meta) {
    if (boundary_validate(b, path) < 0) return -1;
    size_t ntopo;
    int32_t *topo = boundary_xdmf_topology(b, &ntopo);
    if (!topo) {
        log_error("%s: out of memory for dataset /boundary/xdmf_topology", path);
        return -1;
    }
    h5f_writer w;
    if (h5f_create(&w, path, "boundary", BOUNDARY_SCHEMA_VERSION, meta) < 0) {
        free(topo);
        return -1;
    }
    int64_t dim = b->dim;
    int bad = h5f_write_i32(w.file, "boundary/xdmf_topology", topo, ntopo) < 0;
    free(topo);
    if (bad || h5f_write_f64_2d(w.file, "boundary/vertices", b->vert, b->nv, 3) < 0 ||
        h5f_write_i32_2d(w.file, "boundary/faces", b->face, b->nf, 4) < 0 ||
        h5f_write_u8(w.file, "boundary/slip", b->slip, b->nf) < 0 ||
        h5f_write_f64_2d(w.file, "boundary/velocity", b->vel, b->nf, 3) < 0 ||
        h5f_write_i32(w.file, "boundary/group", b->group, b->nf) < 0 ||
        h5f_attr_set_i64(w.file, "boundary", "dim", &dim, 1) < 0) {
        h5f_abort(&w);
        return -1;
    }
    return h5f_commit(&w);
}

int boundary_read_file(const char *path, boundary_set *b) {
    boundary_init(b, 0);
    hid_t f = h5f_open(path, "boundary", BOUNDARY_SCHEMA_VERSION);
    if (f < 0) return -1;
    int64_t dim;
    size_t nv, cv, nf, cf, rv, cvel, ns, ng;
    int rc = -1;
    if (!h5f_exists(f, "boundary")) {
        log_error("%s: group /boundary: not found", path);
        goto out;
    }
    if (h5f_attr_get_i64(f, "boundary", "dim", &dim, 1) < 0) goto out;
    if (dim != 2 && dim != 3) {
        log_error("%s: group /boundary: attribute 'dim' is %" PRId64 ": must be 2 or 3", path, dim);
        goto out;
    }
    b->dim = (int)dim;
    if (h5f_read_f64_2d(f, "boundary/vertices", &b->vert, &nv, &cv) < 0) goto out;
    b->nv = b->vcap = nv;
    if (cv != 3) {
        log_error("%s: dataset /boundary/vertices: %zu columns, expected 3 (x y z)", path, cv);
        goto out;
    }
    if (h5f_read_i32_2d(f, "boundary/faces", &b->face, &nf, &cf) < 0) goto out;
    if (cf != 4) {
        log_error("%s: dataset /boundary/faces: %zu columns, expected 4 (unused slots -1)", path, cf);
        goto out;
    }
    if (h5f_read_u8(f, "boundary/slip", &b->slip, &ns) < 0) goto out;
    if (h5f_read_f64_2d(f, "boundary/velocity", &b->vel, &rv, &cvel) < 0) goto out;
    if (h5f_read_i32(f, "boundary/group", &b->group, &ng) < 0) goto out;
    b->nf = b->fcap = nf;
    if (ns != nf) {
        log_error("%s: dataset /boundary/slip: length %zu, expected %zu (one per face)", path, ns, nf);
        goto out;
    }
    if (rv != nf || cvel != 3) {
        log_error("%s: dataset /boundary/velocity: %zu x %zu, expected %zu x 3", path, rv, cvel, nf);
        goto out;
    }
    if (ng != nf) {
        log_error("%s: dataset /boundary/group: length %zu, expected %zu (one per face)", path, ng, nf);
        goto out;
    }
    if (boundary_validate(b, path) < 0) goto out;
    b->has_xdmf_topology = h5f_exists(f, "boundary/xdmf_topology") > 0;
    rc = 0;
out:
    h5f_close(f);
    if (rc < 0) boundary_free(b);
    return rc;
}

/* One XDMF DataItem naming dataset NAME of the HDF5 file h5 (dims "N" or "N M"). */
static void boundary_xdmf_item(FILE *f, const char *dims, const char *type, int prec,
                               const char *h5, const char *name) {
    fprintf(f, "     <DataItem Dimensions=\"%s\" NumberType=\"%s\" Precision=\"%d\" "
               "Format=\"HDF\">%s:/boundary/%s</DataItem>\n", dims, type, prec, h5, name);
}

int boundary_write_xdmf(const char *path, const char *h5, const boundary_set *b,
                        const double origin[3]) {
    char tmp[4200], nv3[64], nf[32], nf3[64], len[32];
    snprintf(nv3, sizeof nv3, "%zu 3", b->nv);
    snprintf(nf, sizeof nf, "%zu", b->nf);
    snprintf(nf3, sizeof nf3, "%zu 3", b->nf);
    snprintf(len, sizeof len, "%zu", boundary_xdmf_topology_len(b));
    FILE *f = txt_open(path, tmp, sizeof tmp);
    if (!f) return -1;
    fprintf(f, "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
               "  <Information Name=\"origin\" Value=\"%.17g %.17g %.17g\"/>\n"
               "  <Grid Name=\"boundary\" GridType=\"Uniform\">\n"
               "    <Topology TopologyType=\"Mixed\" NumberOfElements=\"%s\">\n",
            origin[0], origin[1], origin[2], nf);
    boundary_xdmf_item(f, len, "Int", 4, h5, "xdmf_topology");
    fprintf(f, "    </Topology>\n    <Geometry GeometryType=\"XYZ\">\n");
    boundary_xdmf_item(f, nv3, "Float", 8, h5, "vertices");
    fprintf(f, "    </Geometry>\n"
               "    <Attribute Name=\"group\" AttributeType=\"Scalar\" Center=\"Cell\">\n");
    boundary_xdmf_item(f, nf, "Int", 4, h5, "group");
    fprintf(f, "    </Attribute>\n"
               "    <Attribute Name=\"slip\" AttributeType=\"Scalar\" Center=\"Cell\">\n");
    boundary_xdmf_item(f, nf, "UChar", 1, h5, "slip");
    fprintf(f, "    </Attribute>\n"
               "    <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Cell\">\n");
    boundary_xdmf_item(f, nf3, "Float", 8, h5, "velocity");
    fprintf(f, "    </Attribute>\n  </Grid>\n </Domain>\n</Xdmf>\n");
    return txt_commit(f, tmp, path);
}
