/* vector: OGR features in the target CRS and their footprints on a terrain grid (see vector.h).
 *
 * Footprints and distances are computed here from the vertex lists (no GEOS needed): polygons by
 * an even-odd scanline through the cell centres of each row, lines by point-segment distances
 * over the cells near each segment. */
#include "vector.h"

#include <cpl_conv.h>
#include <cpl_error.h>
#include <gdal.h>
#include <errno.h>
#include <math.h>
#include <ogr_api.h>
#include <ogr_srs_api.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "log.h"

/* GDAL warnings go to log_warn; errors are only recorded (CPLGetLastErrorMsg) and reported by
 * the caller, naming the file. */
static void vec_cpl_handler(CPLErr cls, CPLErrorNum num, const char *msg) {
    (void)num;
    if (cls == CE_Warning) log_warn("GDAL: %s", msg);
}

static void vec_register(void) {
    static int done = 0;
    if (!done) {
        GDALAllRegister();
        done = 1;
    }
}

static int vec_base_type(OGRwkbGeometryType t) {
    switch (wkbFlatten(t)) {
    case wkbPoint:
    case wkbMultiPoint: return VEC_POINT;
    case wkbLineString:
    case wkbMultiLineString: return VEC_LINE;
    case wkbPolygon:
    case wkbMultiPolygon: return VEC_POLYGON;
    default: return 0;
    }
}

/* A geographic layer whose extent is not in degrees (a GeoJSON file without a "crs" member
 * defaults to WGS 84 in GDAL, whatever its coordinates are). */
static int vec_not_degrees(OGRLayerH lay) {
    OGREnvelope e;
    if (OGR_L_GetExtent(lay, &e, 1) != OGRERR_NONE) return 0;
    return e.MinX < -360 || e.MaxX > 360 || e.MinY < -90.5 || e.MaxY > 90.5;
}

/* The transformation from the layer's CRS to the target (NULL = none needed). -1 on error. */
static int vec_transform(const char *path, OGRLayerH lay, const char *target_wkt,
                         OGRCoordinateTransformationH *ct) {
    *ct = NULL;
    OGRSpatialReferenceH src = OGR_L_GetSpatialRef(lay);
    if (!target_wkt || !*target_wkt) return 0;
    if (!src) {
        log_warn("%s: layer has no coordinate reference system; taken to be in the target CRS",
                 path);
        return 0;
    }
    OGRSpatialReferenceH dst = OSRNewSpatialReference(target_wkt);
    if (!dst) {
        log_error("%s: cannot parse the target CRS: %s", path, CPLGetLastErrorMsg());
        return -1;
    }
    OSRSetAxisMappingStrategy(dst, OAMS_TRADITIONAL_GIS_ORDER);
    OGRSpatialReferenceH s = OSRClone(src);
    OSRSetAxisMappingStrategy(s, OAMS_TRADITIONAL_GIS_ORDER);
    int rc = 0;
    if (OSRIsSame(s, dst)) {
        /* nothing to do */
    } else if (OSRIsLocal(s) && OSRIsLocal(dst)) {
        /* two engineering CRSs: no operation links them; same units = same frame */
        double us = OSRGetLinearUnits(s, NULL), ud = OSRGetLinearUnits(dst, NULL);
        if (fabs(us - ud) > 1e-12 * ud) {
            log_error("%s: the layer's local CRS (%s) and the target local CRS (%s) have "
                      "different units", path, OSRGetName(s) ? OSRGetName(s) : "?",
                      OSRGetName(dst) ? OSRGetName(dst) : "?");
            rc = -1;
        }
    } else if (OSRIsGeographic(s) && !OSRIsGeographic(dst) && vec_not_degrees(lay)) {
        log_warn("%s: layer CRS is geographic (%s) but its coordinates are not degrees; taken to "
                 "be in the target CRS", path, OSRGetName(s) ? OSRGetName(s) : "?");
    } else {
        *ct = OCTNewCoordinateTransformation(s, dst);
        if (!*ct) {
            log_error("%s: cannot transform from the layer's CRS (%s) to the target CRS (%s): %s",
                      path, OSRGetName(s) ? OSRGetName(s) : "?",
                      OSRGetName(dst) ? OSRGetName(dst) : "?", CPLGetLastErrorMsg());
            rc = -1;
        }
    }
    OSRDestroySpatialReference(s);
    OSRDestroySpatialReference(dst);
    return rc;
}

/* Checks feature f's geometry, transforms it with ct and stores it in L. 0 or -1. */
static int vec_add(vec_layer *L, OGRFeatureH f, OGRCoordinateTransformationH ct, size_t *cap) {
    long fid = (long)OGR_F_GetFID(f);
    char label[128];
    vec_layer one = {.n = 1, .f = &(vec_feature){.feat = f, .fid = fid}};
    vec_label(&one, 0, label, sizeof label);
    OGRGeometryH geo = OGR_F_GetGeometryRef(f);
    if (!geo || OGR_G_IsEmpty(geo)) {
        log_error("%s: feature %s: no geometry", L->path, label);
        return -1;
    }
    if (!vec_base_type(OGR_G_GetGeometryType(geo))) {
        OGRGeometryH lin = OGR_G_GetLinearGeometry(geo, 0, NULL);
        if (lin && vec_base_type(OGR_G_GetGeometryType(lin))) {
            OGR_F_SetGeometryDirectly(f, lin);
            geo = lin;
        } else {
            if (lin) OGR_G_DestroyGeometry(lin);
            log_error("%s: feature %s: unsupported geometry type %s (points, lines and polygons "
                      "only)", L->path, label, OGRGeometryTypeToName(OGR_G_GetGeometryType(geo)));
            return -1;
        }
    }
    if (ct && OGR_G_Transform(geo, ct) != OGRERR_NONE) {
        log_error("%s: feature %s: cannot transform to the target CRS: %s", L->path, label,
                  CPLGetLastErrorMsg());
        return -1;
    }
    if (L->n == *cap) {
        size_t nc = *cap ? 2 * *cap : 16;
        vec_feature *nf = realloc(L->f, nc * sizeof *nf);
        if (!nf) {
            log_error("%s: out of memory", L->path);
            return -1;
        }
        L->f = nf;
        *cap = nc;
    }
    L->f[L->n++] = (vec_feature){.feat = f, .type = vec_base_type(OGR_G_GetGeometryType(geo)),
                                 .fid = fid};
    return 0;
}

static int vec_read_layer(vec_layer *L, OGRLayerH lay, OGRCoordinateTransformationH ct) {
    size_t cap = 0;
    OGRFeatureH f;
    OGR_L_ResetReading(lay);
    while ((f = OGR_L_GetNextFeature(lay)) != NULL) {
        if (vec_add(L, f, ct, &cap) < 0) {
            OGR_F_Destroy(f);
            return -1;
        }
    }
    if (CPLGetLastErrorType() == CE_Failure) {
        log_error("%s: cannot read the features: %s", L->path, CPLGetLastErrorMsg());
        return -1;
    }
    if (L->n == 0) {
        log_error("%s: the layer '%s' has no features", L->path, OGR_L_GetName(lay));
        return -1;
    }
    return 0;
}

int vec_read(const char *path, const char *target_wkt, vec_layer *L) {
    memset(L, 0, sizeof *L);
    snprintf(L->path, sizeof L->path, "%s", path ? path : "");
    if (!path || !*path) {
        log_error("vector file: no path given");
        return -1;
    }
    if (access(path, R_OK) != 0) {
        log_error("%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    vec_register();
    CPLPushErrorHandler(vec_cpl_handler);
    CPLErrorReset();
    int rc = -1;
    OGRCoordinateTransformationH ct = NULL;
    GDALDatasetH ds = GDALOpenEx(path, GDAL_OF_VECTOR | GDAL_OF_READONLY, NULL, NULL, NULL);
    if (!ds) {
        const char *m = CPLGetLastErrorMsg();
        log_error("%s: cannot open as a vector file%s%s", path, *m ? ": " : "", m);
        goto out;
    }
    if (GDALDatasetGetLayerCount(ds) < 1) {
        log_error("%s: no layer", path);
        goto out;
    }
    OGRLayerH lay = GDALDatasetGetLayer(ds, 0);
    if (vec_transform(path, lay, target_wkt, &ct) < 0) goto out;
    CPLErrorReset();
    rc = vec_read_layer(L, lay, ct);
out:
    if (ct) OCTDestroyCoordinateTransformation(ct);
    if (ds) GDALClose(ds);
    CPLPopErrorHandler();
    if (rc < 0) vec_free(L);
    return rc;
}

void vec_free(vec_layer *L) {
    if (!L) return;
    for (size_t i = 0; i < L->n; i++) OGR_F_Destroy((OGRFeatureH)L->f[i].feat);
    free(L->f);
    L->f = NULL;
    L->n = 0;
}

/* ---- attributes ---- */

int vec_attr_f64(const vec_layer *L, size_t i, const char *field, double *v) {
    OGRFeatureH f = (OGRFeatureH)L->f[i].feat;
    int k = OGR_F_GetFieldIndex(f, field);
    if (k < 0) return 0;
    char label[128];
    if (!OGR_F_IsFieldSetAndNotNull(f, k)) {
        vec_label(L, i, label, sizeof label);
        log_error("%s: feature %s: field '%s' is empty", L->path, label, field);
        return -1;
    }
    OGRFieldType t = OGR_Fld_GetType(OGR_F_GetFieldDefnRef(f, k));
    if (t == OFTInteger || t == OFTInteger64 || t == OFTReal) {
        *v = OGR_F_GetFieldAsDouble(f, k);
        return 1;
    }
    const char *s = OGR_F_GetFieldAsString(f, k);
    char *end;
    double x = strtod(s, &end);
    while (*end == ' ' || *end == '\t') end++;
    if (end == s || *end || !isfinite(x)) {
        vec_label(L, i, label, sizeof label);
        log_error("%s: feature %s: field '%s' = '%s' is not a number", L->path, label, field, s);
        return -1;
    }
    *v = x;
    return 1;
}

void vec_fields(const vec_layer *L, size_t i, char *buf, size_t cap) {
    OGRFeatureH f = (OGRFeatureH)L->f[i].feat;
    int nf = OGR_F_GetFieldCount(f);
    size_t len = 0;
    buf[0] = 0;
    for (int k = 0; k < nf && len + 1 < cap; k++) {
        int w = snprintf(buf + len, cap - len, "%s%s", k ? ", " : "",
                         OGR_Fld_GetNameRef(OGR_F_GetFieldDefnRef(f, k)));
        if (w < 0) break;
        len += (size_t)w;
    }
    if (nf == 0) snprintf(buf, cap, "none");
}

int vec_attr_str(const vec_layer *L, size_t i, const char *field, char *buf, size_t cap) {
    OGRFeatureH f = (OGRFeatureH)L->f[i].feat;
    int k = OGR_F_GetFieldIndex(f, field);
    if (k < 0) return 0;
    const char *s = OGR_F_IsFieldSetAndNotNull(f, k) ? OGR_F_GetFieldAsString(f, k) : "";
    if (cap) snprintf(buf, cap, "%s", s);
    return 1;
}

void vec_name(const vec_layer *L, size_t i, char *buf, size_t cap) {
    static const char *names[] = {"name", "id"};
    OGRFeatureH f = (OGRFeatureH)L->f[i].feat;
    for (int n = 0; n < 2; n++) {
        int k = OGR_F_GetFieldIndex(f, names[n]);
        if (k >= 0 && OGR_F_IsFieldSetAndNotNull(f, k) && *OGR_F_GetFieldAsString(f, k)) {
            snprintf(buf, cap, "%s", OGR_F_GetFieldAsString(f, k));
            return;
        }
    }
    snprintf(buf, cap, "#%ld", L->f[i].fid);
}

void vec_label(const vec_layer *L, size_t i, char *buf, size_t cap) {
    if (cap < 3) {
        vec_name(L, i, buf, cap);
        return;
    }
    vec_name(L, i, buf + 1, cap - 2);
    if (buf[1] == '#') {
        memmove(buf, buf + 1, strlen(buf + 1) + 1);
        return;
    }
    size_t n = strlen(buf + 1);
    buf[0] = '\'';
    buf[n + 1] = '\'';
    buf[n + 2] = 0;
}

/* ---- geometry walking ---- */

static OGRGeometryH vec_geom(const vec_layer *L, size_t i) {
    return OGR_F_GetGeometryRef((OGRFeatureH)L->f[i].feat);
}

/* Calls fn for every segment of every linestring / ring / point (a point is a zero-length
 * segment) of geometry g. */
typedef void (*vec_seg_fn)(double x0, double y0, double x1, double y1, void *ctx);

static void vec_each_segment(OGRGeometryH g, vec_seg_fn fn, void *ctx) {
    int nsub = OGR_G_GetGeometryCount(g);
    if (nsub > 0) {
        for (int k = 0; k < nsub; k++) vec_each_segment(OGR_G_GetGeometryRef(g, k), fn, ctx);
        return;
    }
    int np = OGR_G_GetPointCount(g);
    if (np == 1) fn(OGR_G_GetX(g, 0), OGR_G_GetY(g, 0), OGR_G_GetX(g, 0), OGR_G_GetY(g, 0), ctx);
    for (int k = 0; k + 1 < np; k++)
        fn(OGR_G_GetX(g, k), OGR_G_GetY(g, k), OGR_G_GetX(g, k + 1), OGR_G_GetY(g, k + 1), ctx);
}

static double vec_seg_dist(double px, double py, double x0, double y0, double x1, double y1) {
    double dx = x1 - x0, dy = y1 - y0, l2 = dx * dx + dy * dy;
    double t = l2 > 0 ? ((px - x0) * dx + (py - y0) * dy) / l2 : 0;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    return hypot(px - (x0 + t * dx), py - (y0 + t * dy));
}

/* Whether edge k -> k + 1 of `ring` crosses the horizontal line y, half-open in y (a vertex on the
 * line counts for one of its two edges); if so *x is where. */
static int vec_edge_crossing(OGRGeometryH ring, int k, double y, double *x) {
    double x0 = OGR_G_GetX(ring, k), y0 = OGR_G_GetY(ring, k);
    double x1 = OGR_G_GetX(ring, k + 1), y1 = OGR_G_GetY(ring, k + 1);
    if ((y0 <= y) == (y1 <= y)) return 0;
    *x = x0 + (y - y0) / (y1 - y0) * (x1 - x0);
    return 1;
}

/* Even-odd crossing count of the horizontal ray from (x, y) towards +x over one polygon's rings
 * (half-open in y, so a vertex on the ray is counted once). */
static int vec_poly_contains(OGRGeometryH poly, double x, double y) {
    int inside = 0;
    for (int r = 0; r < OGR_G_GetGeometryCount(poly); r++) {
        OGRGeometryH ring = OGR_G_GetGeometryRef(poly, r);
        int np = OGR_G_GetPointCount(ring);
        double xc;
        for (int k = 0; k + 1 < np; k++)
            if (vec_edge_crossing(ring, k, y, &xc) && x < xc) inside = !inside;
    }
    return inside;
}

/* Polygon parts of a Polygon or MultiPolygon. */
static int vec_npolys(OGRGeometryH g) {
    return wkbFlatten(OGR_G_GetGeometryType(g)) == wkbPolygon ? 1 : OGR_G_GetGeometryCount(g);
}
static OGRGeometryH vec_poly(OGRGeometryH g, int k) {
    return wkbFlatten(OGR_G_GetGeometryType(g)) == wkbPolygon ? g : OGR_G_GetGeometryRef(g, k);
}

static int vec_contains(OGRGeometryH g, double x, double y) {
    for (int k = 0; k < vec_npolys(g); k++)
        if (vec_poly_contains(vec_poly(g, k), x, y)) return 1;
    return 0;
}

/* ---- footprints ---- */

/* Row/column window [r0, r1) x [c0, c1) of the cells whose centres may lie in the map box. */
static int vec_window(const ter_grid *g, double xmin, double xmax, double ymin, double ymax,
                      size_t w[4]) {
    double c0 = ceil((xmin - g->gt[0]) / g->gt[1] - 0.5), c1 = floor((xmax - g->gt[0]) / g->gt[1] - 0.5);
    double r0 = ceil((ymax - g->gt[3]) / g->gt[5] - 0.5), r1 = floor((ymin - g->gt[3]) / g->gt[5] - 0.5);
    if (c0 < 0) c0 = 0;
    if (r0 < 0) r0 = 0;
    if (c1 > (double)g->nx - 1) c1 = (double)g->nx - 1;
    if (r1 > (double)g->ny - 1) r1 = (double)g->ny - 1;
    if (!(c0 <= c1 && r0 <= r1)) return 0;
    w[0] = (size_t)r0;
    w[1] = (size_t)r1 + 1;
    w[2] = (size_t)c0;
    w[3] = (size_t)c1 + 1;
    return 1;
}

int vec_feature_window(const vec_layer *L, size_t i, const ter_grid *g, size_t w[4]) {
    OGREnvelope e;
    OGR_G_GetEnvelope(vec_geom(L, i), &e);
    return vec_window(g, e.MinX, e.MaxX, e.MinY, e.MaxY, w);
}

static int vec_cmp_f64(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Crossings of one polygon part's rings with the horizontal line y (half-open in y), into xs
 * (grown as needed). Returns the count or -1 (out of memory). */
static long vec_crossings(OGRGeometryH poly, double y, double **xs, size_t *cap) {
    size_t n = 0;
    for (int r = 0; r < OGR_G_GetGeometryCount(poly); r++) {
        OGRGeometryH ring = OGR_G_GetGeometryRef(poly, r);
        int np = OGR_G_GetPointCount(ring);
        double xc;
        for (int k = 0; k + 1 < np; k++) {
            if (!vec_edge_crossing(ring, k, y, &xc)) continue;
            if (n == *cap) {
                size_t nc = *cap ? 2 * *cap : 64;
                double *nx = realloc(*xs, nc * sizeof *nx);
                if (!nx) return -1;
                *xs = nx;
                *cap = nc;
            }
            (*xs)[n++] = xc;
        }
    }
    qsort(*xs, n, sizeof **xs, vec_cmp_f64);
    return (long)n;
}

/* Even-odd scanline through the cell centres of each row: with the crossings sorted, the centres
 * in [xs[2j], xs[2j+1]) are inside (the same rule as vec_poly_contains). Parts are OR'ed; hit
 * counts each cell once. */
static long vec_raster_polygon(const vec_layer *L, OGRGeometryH geo, const ter_grid *g,
                               uint8_t *mask, uint8_t value) {
    OGREnvelope e;
    OGR_G_GetEnvelope(geo, &e);
    size_t w[4];
    if (!vec_window(g, e.MinX, e.MaxX, e.MinY, e.MaxY, w)) return 0;
    size_t wc = w[3] - w[2], cap = 0;
    uint8_t *hit = calloc((w[1] - w[0]) * wc, 1);
    double *xs = NULL;
    long n = 0;
    if (!hit) goto oom;
    for (int p = 0; p < vec_npolys(geo); p++)
        for (size_t r = w[0]; r < w[1]; r++) {
            double X, Y;
            ter_cell_centre(g, r, 0, &X, &Y);
            long nx = vec_crossings(vec_poly(geo, p), Y, &xs, &cap);
            if (nx < 0) goto oom;
            for (long j = 0; j + 1 < nx; j += 2) {
                double a = ceil((xs[j] - g->gt[0]) / g->gt[1] - 0.5);
                double b = ceil((xs[j + 1] - g->gt[0]) / g->gt[1] - 0.5);
                if (a < (double)w[2]) a = (double)w[2];
                if (b > (double)w[3]) b = (double)w[3];
                for (double fc = a; fc < b; fc++) {
                    size_t c = (size_t)fc;
                    if (hit[(r - w[0]) * wc + c - w[2]]) continue;
                    hit[(r - w[0]) * wc + c - w[2]] = 1;
                    mask[r * g->nx + c] = value;
                    n++;
                }
            }
        }
    free(hit);
    free(xs);
    return n;
oom:
    free(hit);
    free(xs);
    log_error("%s: out of memory rasterising a polygon", L->path);
    return -1;
}

typedef struct {
    const ter_grid *g;
    double half;      /* half width (m) */
    size_t w[4];      /* window of the whole feature */
    uint8_t *hit;     /* cells of the window already marked */
    uint8_t *mask;
    uint8_t value;
    long n;
} vec_line_ctx;

static void vec_line_seg(double x0, double y0, double x1, double y1, void *vctx) {
    vec_line_ctx *k = vctx;
    size_t w[4];
    double h = k->half;
    if (!vec_window(k->g, fmin(x0, x1) - h, fmax(x0, x1) + h, fmin(y0, y1) - h, fmax(y0, y1) + h, w))
        return;
    size_t wc = k->w[3] - k->w[2];
    for (size_t r = w[0]; r < w[1]; r++)
        for (size_t c = w[2]; c < w[3]; c++) {
            uint8_t *hit = &k->hit[(r - k->w[0]) * wc + (c - k->w[2])];
            if (*hit) continue;
            double X, Y;
            ter_cell_centre(k->g, r, c, &X, &Y);
            if (vec_seg_dist(X, Y, x0, y0, x1, y1) <= h) {
                *hit = 1;
                k->mask[r * k->g->nx + c] = k->value;
                k->n++;
            }
        }
}

static long vec_raster_line(const vec_layer *L, OGRGeometryH geo, double width,
                            const ter_grid *g, uint8_t *mask, uint8_t value) {
    OGREnvelope e;
    OGR_G_GetEnvelope(geo, &e);
    vec_line_ctx k = {.g = g, .half = width / 2, .mask = mask, .value = value};
    if (!vec_window(g, e.MinX - k.half, e.MaxX + k.half, e.MinY - k.half, e.MaxY + k.half, k.w))
        return 0;
    k.hit = calloc((k.w[1] - k.w[0]) * (k.w[3] - k.w[2]), 1);
    if (!k.hit) {
        log_error("%s: out of memory rasterising a line", L->path);
        return -1;
    }
    vec_each_segment(geo, vec_line_seg, &k);
    free(k.hit);
    return k.n;
}

static long vec_raster_points(OGRGeometryH geo, const ter_grid *g, uint8_t *mask, uint8_t value) {
    int nsub = OGR_G_GetGeometryCount(geo);
    long n = 0;
    for (int k = 0; k < (nsub > 0 ? nsub : 1); k++) {
        OGRGeometryH p = nsub > 0 ? OGR_G_GetGeometryRef(geo, k) : geo;
        size_t r, c;
        if (OGR_G_GetPointCount(p) < 1 || ter_cell_of(g, OGR_G_GetX(p, 0), OGR_G_GetY(p, 0), &r, &c))
            continue;
        mask[r * g->nx + c] = value;
        n++;
    }
    return n;
}

long vec_rasterize(const vec_layer *L, size_t i, double line_width, const ter_grid *g,
                   uint8_t *mask, uint8_t value) {
    OGRGeometryH geo = vec_geom(L, i);
    char label[128];
    switch (L->f[i].type) {
    case VEC_POLYGON: return vec_raster_polygon(L, geo, g, mask, value);
    case VEC_LINE:
        if (!(line_width > 0)) {
            vec_label(L, i, label, sizeof label);
            log_error("%s: feature %s is a line: it needs a width > 0 (got %g)", L->path, label,
                      line_width);
            return -1;
        }
        return vec_raster_line(L, geo, line_width, g, mask, value);
    case VEC_POINT: return vec_raster_points(geo, g, mask, value);
    }
    vec_label(L, i, label, sizeof label);
    log_error("%s: feature %s: unsupported geometry", L->path, label);
    return -1;
}

void vec_envelope(const vec_layer *L, size_t i, double env[4]) {
    OGREnvelope e;
    OGR_G_GetEnvelope(vec_geom(L, i), &e);
    env[0] = e.MinX;
    env[1] = e.MaxX;
    env[2] = e.MinY;
    env[3] = e.MaxY;
}

typedef struct {
    double x, y, d;
} vec_dist_ctx;

static void vec_dist_seg(double x0, double y0, double x1, double y1, void *vctx) {
    vec_dist_ctx *k = vctx;
    double d = vec_seg_dist(k->x, k->y, x0, y0, x1, y1);
    if (d < k->d) k->d = d;
}

double vec_distance(const vec_layer *L, size_t i, double X, double Y) {
    OGRGeometryH geo = vec_geom(L, i);
    if (L->f[i].type == VEC_POLYGON && vec_contains(geo, X, Y)) return 0;
    vec_dist_ctx k = {X, Y, INFINITY};
    vec_each_segment(geo, vec_dist_seg, &k);
    return k.d;
}

/* ---- segments and points, for the solver's sections and monitors ---- */

typedef struct {
    double *xy;
    size_t n, cap;
    int fail;
} vec_seg_list;

static void vec_seg_push(double x0, double y0, double x1, double y1, void *vctx) {
    vec_seg_list *l = vctx;
    if (l->fail) return;
    if (l->n == l->cap) {
        size_t cap = l->cap ? 2 * l->cap : 16;
        double *xy = realloc(l->xy, 4 * cap * sizeof(double));
        if (!xy) {
            l->fail = 1;
            return;
        }
        l->xy = xy;
        l->cap = cap;
    }
    double *s = l->xy + 4 * l->n++;
    s[0] = x0;
    s[1] = y0;
    s[2] = x1;
    s[3] = y1;
}

long vec_segments(const vec_layer *L, size_t i, double **xy) {
    vec_seg_list l = {NULL, 0, 0, 0};
    vec_each_segment(vec_geom(L, i), vec_seg_push, &l);
    if (l.fail) {
        free(l.xy);
        *xy = NULL;
        log_error("%s: out of memory", L->path);
        return -1;
    }
    *xy = l.xy;
    return (long)l.n;
}

void vec_point_xyz(const vec_layer *L, size_t i, double xyz[3]) {
    OGRGeometryH g = vec_geom(L, i);
    while (OGR_G_GetGeometryCount(g) > 0) g = OGR_G_GetGeometryRef(g, 0);
    xyz[0] = OGR_G_GetX(g, 0);
    xyz[1] = OGR_G_GetY(g, 0);
    xyz[2] = OGR_G_GetCoordinateDimension(g) >= 3 ? OGR_G_GetZ(g, 0) : NAN;
}
