/* vector: OGR features in the target CRS and their footprints on a terrain grid (see vector.h).
 *
 * Footprints are GDAL's (GDALRasterizeGeometries on a MEM raster of the feature's window of
 * cells; a line is first buffered by GEOS), distances GEOS's (OGR_G_Distance). */
#include "vector.h"

#include <cpl_conv.h>
#include <cpl_error.h>
#include <gdal.h>
#include <gdal_alg.h>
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

/* GDAL samples each cell at its centre moved by these fractions of a cell towards +column (east)
 * and -row (north), so that a centre on an edge is decided as if just east (or north) of it: on
 * its own, GDALRasterizeGeometries burns a centre on an east-west edge into both polygons that
 * share the edge (two water bodies would overlap there), and the moved centre lies in one. The
 * moves exceed the rounding of GDAL's pixel coordinates (< 1e-9 cell on a UTM grid) and are far
 * below the precision of drawn vertices; the east move is 1024 times the north one, so only an
 * edge within 1/1024 of east-west is decided by the north move. */
#define VEC_TIE_COL 0x1p-14
#define VEC_TIE_ROW 0x1p-24

/* Rasterises the n polygons geo (map coordinates of g) on the cells of window w with
 * GDALRasterizeGeometries, without ALL_TOUCHED: the cells whose centre lies inside a polygon
 * (even-odd over its rings; ties as VEC_TIE_*). Each polygon is burnt on its own, so
 * overlapping parts of a feature are OR'ed (one even-odd set of all their rings would cancel the
 * overlap). Sets mask[r * nx + c] = value on every burnt cell and returns their count, or -1
 * after log_error naming feature i of L. */
static long vec_burn(const vec_layer *L, size_t i, OGRGeometryH *geo, int n, const size_t w[4],
                     const ter_grid *g, uint8_t *mask, uint8_t value) {
    int wr = (int)(w[1] - w[0]), wc = (int)(w[3] - w[2]), band = 1;
    double gt[6] = {g->gt[0] + ((double)w[2] + VEC_TIE_COL) * g->gt[1], g->gt[1], 0,
                    g->gt[3] + ((double)w[0] - VEC_TIE_ROW) * g->gt[5], 0, g->gt[5]};
    uint8_t *cells = malloc((size_t)wr * (size_t)wc);
    double *burn = malloc((size_t)(n > 0 ? n : 1) * sizeof *burn);
    long hit = -1;
    vec_register();
    CPLPushErrorHandler(vec_cpl_handler);
    CPLErrorReset();
    GDALDatasetH ds = GDALCreate(GDALGetDriverByName("MEM"), "", wc, wr, 1, GDT_Byte, NULL);
    CPLErr e = cells && burn && ds ? GDALSetGeoTransform(ds, gt) : CE_Failure;
    for (int k = 0; burn && k < n; k++) burn[k] = 1;
    if (e == CE_None)
        e = GDALRasterizeGeometries(ds, 1, &band, n, geo, NULL, NULL, burn, NULL, NULL, NULL);
    if (e == CE_None)
        e = GDALRasterIO(GDALGetRasterBand(ds, 1), GF_Read, 0, 0, wc, wr, cells, wc, wr, GDT_Byte,
                         0, 0);
    CPLPopErrorHandler();
    if (e == CE_None) {
        hit = 0;
        for (size_t r = 0; r < (size_t)wr; r++)
            for (size_t c = 0; c < (size_t)wc; c++)
                if (cells[r * (size_t)wc + c]) {
                    mask[(w[0] + r) * g->nx + w[2] + c] = value;
                    hit++;
                }
    } else {
        char label[128];
        vec_label(L, i, label, sizeof label);
        log_error("%s: feature %s: cannot rasterise it on %d x %d cells: %s", L->path, label, wc,
                  wr, *CPLGetLastErrorMsg() ? CPLGetLastErrorMsg() : "out of memory");
    }
    if (ds) GDALClose(ds);
    free(cells);
    free(burn);
    return hit;
}

/* vec_burn() of polygon geo, or of each part of a MultiPolygon, on the window of the cells whose
 * centres lie in its bounding box. 0 when that misses the grid. */
static long vec_burn_parts(const vec_layer *L, size_t i, OGRGeometryH geo, const ter_grid *g,
                           uint8_t *mask, uint8_t value) {
    OGREnvelope e;
    OGR_G_GetEnvelope(geo, &e);
    size_t w[4];
    if (!vec_window(g, e.MinX, e.MaxX, e.MinY, e.MaxY, w)) return 0;
    int multi = OGR_GT_IsSubClassOf(wkbFlatten(OGR_G_GetGeometryType(geo)), wkbGeometryCollection);
    int n = multi ? OGR_G_GetGeometryCount(geo) : 1;
    OGRGeometryH *part = malloc((size_t)(n > 0 ? n : 1) * sizeof *part);
    if (!part) {
        log_error("%s: out of memory rasterising a feature", L->path);
        return -1;
    }
    for (int k = 0; k < n; k++) part[k] = multi ? OGR_G_GetGeometryRef(geo, k) : geo;
    long hit = vec_burn(L, i, part, n, w, g, mask, value);
    free(part);
    return hit;
}

/* Segments per quarter circle of the round caps and joins of a line's buffer: a centre is
 * missed only when it lies within half_width x (1 - cos(pi / 256)) = 7.5e-5 half widths of the
 * round part of the exact band. */
#define VEC_BUFFER_QUADSEGS 64

/* A line of width `width`: the cells whose centre lies inside its buffer of width / 2 (GEOS,
 * round caps and joins). */
static long vec_burn_line(const vec_layer *L, size_t i, OGRGeometryH geo, double width,
                          const ter_grid *g, uint8_t *mask, uint8_t value) {
    CPLPushErrorHandler(vec_cpl_handler);
    CPLErrorReset();
    OGRGeometryH band = OGR_G_Buffer(geo, width / 2, VEC_BUFFER_QUADSEGS);
    CPLPopErrorHandler();
    if (!band) {
        char label[128];
        vec_label(L, i, label, sizeof label);
        log_error("%s: feature %s: cannot buffer the line by %g m: %s", L->path, label,
                  width / 2, CPLGetLastErrorMsg());
        return -1;
    }
    long hit = vec_burn_parts(L, i, band, g, mask, value);
    OGR_G_DestroyGeometry(band);
    return hit;
}

/* The cells that hold the points of geo (ter_cell_of, the grid's one point-to-cell rule). */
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
    case VEC_POLYGON: return vec_burn_parts(L, i, geo, g, mask, value);
    case VEC_LINE:
        if (!(line_width > 0)) {
            vec_label(L, i, label, sizeof label);
            log_error("%s: feature %s is a line: it needs a width > 0 (got %g)", L->path, label,
                      line_width);
            return -1;
        }
        return vec_burn_line(L, i, geo, line_width, g, mask, value);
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

double vec_distance(const vec_layer *L, size_t i, double X, double Y) {
    OGRGeometryH p = OGR_G_CreateGeometry(wkbPoint);
    OGR_G_SetPoint_2D(p, 0, X, Y);
    CPLPushErrorHandler(vec_cpl_handler);
    double d = OGR_G_Distance(vec_geom(L, i), p);
    CPLPopErrorHandler();
    OGR_G_DestroyGeometry(p);
    return d;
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
