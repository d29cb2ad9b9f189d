/* qgis: the run of spate-qgis (see qgis.h): the maps and damage layers read with GDAL/OGR, the
 * styles and the project written together. */
#include "qgis.h"

#include <cpl_conv.h>
#include <cpl_error.h>
#include <cpl_string.h>
#include <dirent.h>
#include <errno.h>
#include <gdal.h>
#include <limits.h>
#include <ogr_api.h>
#include <ogr_srs_api.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "../../common/log.h"

/* The maps spate-qgis styles, in the order of the project's flood-map group (the terrain is
 * drawn at the bottom). The ramps follow the quicklooks of spate-maxfields: blue depths, yellow
 * to red speeds, red (early) to blue (late) times. */
static const qgs_look qgs_looks[] = {
    {"max_depth", QGS_RAMP, &qml_blues, 1, 1},
    {"max_speed", QGS_RAMP, &qml_ylorrd, 1, 1},
    {"hazard_class", QGS_PALETTE, NULL, 0, 1},
    {"arrival_time", QGS_RAMP, &qml_rdylbu, 0, 0},
    {"max_q", QGS_RAMP, &qml_pubu, 1, 1},
    {"hazard_rating", QGS_RAMP, &qml_orrd, 1, 1},
    {"max_level", QGS_RAMP, &qml_gnbu, 0, 0},
    {"wet_duration", QGS_RAMP, &qml_purples, 1, 1},
    {"time_of_max_depth", QGS_RAMP, &qml_rdylbu, 0, 0},
    {"depth_", QGS_RAMP, &qml_blues, 1, 1},
    {"q_", QGS_RAMP, &qml_pubu, 1, 1},
    {"terrain", QGS_HILLSHADE, NULL, 0, 0},
};
#define QGS_NLOOKS (sizeof qgs_looks / sizeof qgs_looks[0])
#define QGS_TERRAIN "terrain"
#define QGS_STYLES_TABLE "layer_styles"

/* GDAL warnings go to log_warn; errors are kept for CPLGetLastErrorMsg(). */
static void qgs_cpl_handler(CPLErr cls, CPLErrorNum num, const char *msg) {
    (void)num;
    if (cls == CE_Warning) log_warn("GDAL: %s", msg);
}

/* ---- paths */

/* The path of `path` (an existing file) in a project in folder `dir` (absolute, real): "./REL"
 * when it lies inside dir, else its absolute path with a warning. A plain prefix test, not
 * CPLExtractRelativePath, which compares without regard to case. 0, or -1 after log_error. */
static int qgs_source(const char *dir, const char *path, char *out, size_t cap) {
    char *abs = realpath(path, NULL);
    if (!abs) {
        log_error("%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    size_t n = strlen(dir);
    int inside = strncmp(abs, dir, n) == 0 && (abs[n] == '/' || (n == 1 && dir[0] == '/'));
    if (inside) snprintf(out, cap, "./%s", abs + (n == 1 ? 1 : n + 1));
    else {
        snprintf(out, cap, "%s", abs);
        log_warn("%s: not inside the project's folder %s: the project names it by its absolute "
                 "path", path, dir);
    }
    free(abs);
    return 0;
}

/* The real path of the folder of `file` (the project), which must exist; malloc'ed or NULL
 * after log_error. */
static char *qgs_project_dir(const char *file) {
    char *copy = CPLStrdup(CPLGetPath(file));
    char *dir = realpath(copy[0] ? copy : ".", NULL);
    if (!dir) log_error("%s: the project's folder '%s' cannot be used: %s", file,
                        copy[0] ? copy : ".", strerror(errno));
    CPLFree(copy);
    return dir;
}

/* ---- CRS, statistics and classes of a raster */

/* WKT2 and "AUTHORITY:CODE" of srs (NULL: none). */
static void qgs_crs(OGRSpatialReferenceH srs, char **wkt, char *authid, size_t cap) {
    *wkt = NULL;
    authid[0] = '\0';
    if (!srs) return;
    const char *opts[] = {"FORMAT=WKT2_2018", NULL};
    if (OSRExportToWktEx(srs, wkt, opts) != OGRERR_NONE) {
        CPLFree(*wkt);
        *wkt = NULL;
    }
    const char *an = OSRGetAuthorityName(srs, NULL), *ac = OSRGetAuthorityCode(srs, NULL);
    if (an && ac) snprintf(authid, cap, "%s:%s", an, ac);
}

/* min and max of band b over its cells with a value: the file's statistics when it stores
 * exact ones, else computed exactly (GDALComputeRasterMinMax stores nothing, so no side-car
 * file appears beside the map); r->empty when no cell has a value. */
static void qgs_statistics(GDALRasterBandH b, qgs_raster *r) {
    double mn, mx, mm[2];
    r->stored = GDALGetRasterStatistics(b, FALSE, FALSE, &mn, &mx, NULL, NULL) == CE_None;
    if (!r->stored) {
        CPLErrorReset();
        if (GDALComputeRasterMinMax(b, FALSE, mm) == CE_None) {
            mn = mm[0];
            mx = mm[1];
        } else {
            mn = mx = 0;
            r->empty = 1;
            CPLErrorReset();
        }
    }
    r->min = mn;
    r->max = mx;
}

/* The name of class v: the band's category name, else its CLASS_<v> metadata (spate-maxfields
 * writes both); "" when it has neither. */
static void qgs_class_name(GDALRasterBandH b, char **names, int v, char *buf, size_t cap) {
    char key[32];
    snprintf(key, sizeof key, "CLASS_%d", v);
    const char *meta = GDALGetMetadataItem(b, key, NULL);
    if (names && v < CSLCount(names) && names[v][0]) snprintf(buf, cap, "%s", names[v]);
    else snprintf(buf, cap, "%s", meta ? meta : "");
}

/* The classes of a paletted map: every value of its colour table that has a name, but nodata
 * and, with look->zero_clear, 0 (not flooded: not drawn). The colours are the table's (a
 * GeoTIFF's colour map has no alpha: every class is opaque). 0, or -1 after log_error (no
 * colour table, no named class). */
static int qgs_classes(GDALRasterBandH b, qgs_raster *r) {
    GDALColorTableH ct = GDALGetRasterColorTable(b);
    if (!ct) {
        log_error("%s: no colour table (spate-maxfields writes one): its classes cannot be "
                  "styled", r->path);
        return -1;
    }
    int n = GDALGetColorEntryCount(ct), has_nd = 0;
    double nd = GDALGetRasterNoDataValue(b, &has_nd);
    char **names = GDALGetRasterCategoryNames(b);
    r->cls = calloc((size_t)(n > 0 ? n : 1), sizeof *r->cls);
    if (!r->cls) {
        log_error("%s: out of memory", r->path);
        return -1;
    }
    for (int v = 0; v < n; v++) {
        const GDALColorEntry *e = GDALGetColorEntry(ct, v);
        qgs_class *c = &r->cls[r->ncls];
        qgs_class_name(b, names, v, c->name, sizeof c->name);
        if (!e || !c->name[0] || (has_nd && nd == v) || (v == 0 && r->look->zero_clear)) continue;
        c->value = v;
        c->rgba[0] = (uint8_t)e->c1;
        c->rgba[1] = (uint8_t)e->c2;
        c->rgba[2] = (uint8_t)e->c3;
        c->rgba[3] = (uint8_t)e->c4;
        r->ncls++;
    }
    if (r->ncls == 0) {
        log_error("%s: no value of its colour table has a class name (categories or CLASS_<n> "
                  "metadata): no class to style", r->path);
        return -1;
    }
    return 0;
}

/* Opens MAPS/STEM.tif and reads what its style and layer need. 0, or -1 after log_error. */
static int qgs_read_raster(const char *maps, const char *stem, const qgs_look *look,
                           qgs_raster *r) {
    memset(r, 0, sizeof *r);
    r->look = look;
    snprintf(r->stem, sizeof r->stem, "%s", stem);
    snprintf(r->path, sizeof r->path, "%s/%s.tif", maps, stem);
    CPLErrorReset();
    GDALDatasetH ds = GDALOpenEx(r->path, GDAL_OF_RASTER | GDAL_OF_READONLY, NULL, NULL, NULL);
    if (!ds) {
        log_error("%s: cannot open as a raster: %s", r->path, CPLGetLastErrorMsg());
        return -1;
    }
    double gt[6];
    int rc = -1;
    if (GDALGetRasterCount(ds) < 1 || GDALGetGeoTransform(ds, gt) != CE_None) {
        log_error("%s: %s", r->path, GDALGetRasterCount(ds) < 1 ? "no band" : "no geotransform");
        goto out;
    }
    double x1 = gt[0] + GDALGetRasterXSize(ds) * gt[1], y1 = gt[3] + GDALGetRasterYSize(ds) * gt[5];
    r->extent[0] = gt[0] < x1 ? gt[0] : x1;
    r->extent[2] = gt[0] < x1 ? x1 : gt[0];
    r->extent[1] = gt[3] < y1 ? gt[3] : y1;
    r->extent[3] = gt[3] < y1 ? y1 : gt[3];
    qgs_crs(GDALGetSpatialRef(ds), &r->wkt, r->authid, sizeof r->authid);
    GDALRasterBandH b = GDALGetRasterBand(ds, 1);
    snprintf(r->unit, sizeof r->unit, "%s", GDALGetRasterUnitType(b));
    qgs_statistics(b, r);
    rc = look->render == QGS_PALETTE ? qgs_classes(b, r) : 0;
out:
    GDALClose(ds);
    return rc;
}

/* Frees what qgs_read_raster allocated in r. */
static void qgs_raster_free(qgs_raster *r) {
    CPLFree(r->wkt);
    free(r->cls);
}

/* ---- the maps folder */

/* The look of a map file name (STEM.tif): its row of qgs_looks, or NULL. */
static const qgs_look *qgs_look_of(const char *stem) {
    for (size_t k = 0; k < QGS_NLOOKS; k++) {
        const char *s = qgs_looks[k].stem;
        size_t n = strlen(s);
        if (s[n - 1] == '_' ? strncmp(stem, s, n) == 0 && stem[n] : strcmp(stem, s) == 0)
            return &qgs_looks[k];
    }
    return NULL;
}

/* qsort order of the maps: by their row of qgs_looks, then by the number after the prefix
 * (depth_20 before depth_100), then by name. */
static int qgs_map_order(const void *pa, const void *pb) {
    const qgs_raster *a = pa, *b = pb;
    if (a->look != b->look) return a->look < b->look ? -1 : 1;
    size_t n = strlen(a->look->stem);
    double ta = strtod(a->stem + n, NULL), tb = strtod(b->stem + n, NULL);
    if (ta != tb) return ta < tb ? -1 : 1;
    return strcmp(a->stem, b->stem);
}

/* The maps of folder `maps` that spate-qgis knows, read and in the project's order (other .tif
 * files are named in a log line and left out). 0, or -1 after log_error (the folder cannot be
 * read, no flood map in it, a map GDAL cannot read). */
static int qgs_read_maps(const char *maps, qgs_raster **out, size_t *n) {
    DIR *d = opendir(maps);
    if (!d) {
        log_error("%s: cannot read the maps folder: %s", maps, strerror(errno));
        return -1;
    }
    size_t cap = 16;
    qgs_raster *r = malloc(cap * sizeof *r);
    int rc = r ? 0 : -1;
    const struct dirent *e;
    while (rc == 0 && (e = readdir(d))) {
        size_t len = strlen(e->d_name);
        if (len < 5 || strcmp(e->d_name + len - 4, ".tif") != 0 || len - 4 >= sizeof r->stem)
            continue;
        char stem[sizeof r->stem];
        snprintf(stem, sizeof stem, "%.*s", (int)(len - 4), e->d_name);
        const qgs_look *look = qgs_look_of(stem);
        if (!look) {
            log_info("%s/%s: not a map spate-qgis knows: left out", maps, e->d_name);
            continue;
        }
        if (*n == cap) {
            qgs_raster *g = realloc(r, 2 * cap * sizeof *r);
            if (!g) {
                log_error("%s: out of memory", maps);
                rc = -1;
                break;
            }
            r = g;
            cap *= 2;
        }
        rc = qgs_read_raster(maps, stem, look, &r[*n]);
        (*n)++;
    }
    closedir(d);
    if (!r) log_error("%s: out of memory", maps);
    *out = r;
    if (rc < 0) return -1;
    size_t flood = 0;
    for (size_t i = 0; i < *n; i++) flood += r[i].look->render != QGS_HILLSHADE;
    if (flood == 0) {
        log_error("%s: no flood map (max_depth.tif, ...: spate-maxfields' rasters)", maps);
        return -1;
    }
    if (flood == *n)
        log_warn("%s/%s.tif: not found: the project has no hillshade of the terrain", maps,
                 QGS_TERRAIN);
    qsort(r, *n, sizeof *r, qgs_map_order);
    return 0;
}

/* ---- the damage layers */

/* OGR's flat geometry type as QGIS names it in a project (wkbType). */
static const char *qgs_wkb_name(OGRwkbGeometryType t) {
    switch (wkbFlatten(t)) {
    case wkbPoint: return "Point";
    case wkbLineString: return "LineString";
    case wkbPolygon: return "Polygon";
    case wkbMultiPoint: return "MultiPoint";
    case wkbMultiLineString: return "MultiLineString";
    case wkbMultiPolygon: return "MultiPolygon";
    default: return "Unknown";
    }
}

/* The QML of layer `name` (geometry column geom) in the layer_styles table `styles`: the
 * default one (useAsDefault), else the first. NULL when the table has none for it. */
static char *qgs_stored_qml(OGRLayerH styles, const char *name, const char *geom) {
    char *best = NULL;
    int best_default = 0;
    OGR_L_ResetReading(styles);
    OGRFeatureDefnH fd = OGR_L_GetLayerDefn(styles);
    int i_tab = OGR_FD_GetFieldIndex(fd, "f_table_name"),
        i_geom = OGR_FD_GetFieldIndex(fd, "f_geometry_column"),
        i_qml = OGR_FD_GetFieldIndex(fd, "styleQML"), i_def = OGR_FD_GetFieldIndex(fd, "useAsDefault");
    if (i_tab < 0 || i_qml < 0) return NULL;
    OGRFeatureH f;
    while ((f = OGR_L_GetNextFeature(styles))) {
        int match = strcmp(OGR_F_GetFieldAsString(f, i_tab), name) == 0 &&
                    (i_geom < 0 || !OGR_F_IsFieldSetAndNotNull(f, i_geom) ||
                     strcmp(OGR_F_GetFieldAsString(f, i_geom), geom) == 0);
        int def = i_def >= 0 && OGR_F_GetFieldAsInteger(f, i_def);
        if (match && (!best || (def && !best_default))) {
            free(best);
            best = strdup(OGR_F_GetFieldAsString(f, i_qml));
            best_default = def;
        }
        OGR_F_Destroy(f);
    }
    return best;
}

/* The style of v from layer_styles (NULL table or no row: none, with a warning). 0, or -1
 * after log_error when the stored QML is not a QGIS style. */
static int qgs_vector_style(const char *gpkg, OGRLayerH styles, OGRLayerH lay, qgs_vector *v) {
    char *qml = styles ? qgs_stored_qml(styles, v->name, OGR_L_GetGeometryColumn(lay)) : NULL;
    if (!qml) {
        log_warn("%s: layer %s has no style in its %s table: QGIS draws it with its default",
                 gpkg, v->name, QGS_STYLES_TABLE);
        return 0;
    }
    CPLErrorReset();
    v->style = CPLParseXMLString(qml);
    free(qml);
    v->root = v->style ? CPLGetXMLNode(v->style, "=qgis") : NULL;
    if (!v->root) {
        log_error("%s: %s: the style of layer %s is not a QGIS style (no <qgis> element)%s%s",
                  gpkg, QGS_STYLES_TABLE, v->name, *CPLGetLastErrorMsg() ? ": " : "",
                  CPLGetLastErrorMsg());
        return -1;
    }
    return 0;
}

/* One layer of the damage GeoPackage as a project layer. 0, or -1 after log_error. */
static int qgs_read_layer(const char *gpkg, const char *gpkg_source, OGRLayerH lay,
                          OGRLayerH styles, qgs_vector *v) {
    memset(v, 0, sizeof *v);
    snprintf(v->name, sizeof v->name, "%s", OGR_L_GetName(lay));
    snprintf(v->source, sizeof v->source, "%s|layername=%s", gpkg_source, v->name);
    snprintf(v->geom, sizeof v->geom, "%s", qgs_wkb_name(OGR_L_GetGeomType(lay)));
    qgs_crs(OGR_L_GetSpatialRef(lay), &v->wkt, v->authid, sizeof v->authid);
    OGREnvelope env;
    if (OGR_L_GetExtent(lay, &env, TRUE) == OGRERR_NONE) {
        v->extent[0] = env.MinX;
        v->extent[1] = env.MinY;
        v->extent[2] = env.MaxX;
        v->extent[3] = env.MaxY;
    }
    return qgs_vector_style(gpkg, styles, lay, v);
}

/* Frees what qgs_read_layer allocated in v. */
static void qgs_vector_free(qgs_vector *v) {
    CPLFree(v->wkt);
    if (v->style) CPLDestroyXMLNode(v->style);
}

/* The layers with geometry of the damage GeoPackage (not its layer_styles table), each with its
 * stored style. 0, or -1 after log_error. */
static int qgs_read_damage(const char *gpkg, const char *dir, qgs_vector **out, size_t *n) {
    char source[1100];
    if (qgs_source(dir, gpkg, source, sizeof source) < 0) return -1;
    CPLErrorReset();
    GDALDatasetH ds = GDALOpenEx(gpkg, GDAL_OF_VECTOR | GDAL_OF_READONLY, NULL, NULL, NULL);
    if (!ds) {
        log_error("%s: cannot open as a vector file: %s", gpkg, CPLGetLastErrorMsg());
        return -1;
    }
    int nl = GDALDatasetGetLayerCount(ds), rc = 0;
    OGRLayerH styles = GDALDatasetGetLayerByName(ds, QGS_STYLES_TABLE);
    *out = calloc((size_t)(nl > 0 ? nl : 1), sizeof **out);
    if (!*out) {
        log_error("%s: out of memory", gpkg);
        rc = -1;
    }
    for (int i = 0; rc == 0 && i < nl; i++) {
        OGRLayerH lay = GDALDatasetGetLayer(ds, i);
        if (lay == styles || OGR_L_GetGeomType(lay) == wkbNone) continue;
        rc = qgs_read_layer(gpkg, source, lay, styles, &(*out)[*n]);
        (*n)++;
    }
    GDALClose(ds);
    if (rc == 0 && *n == 0) {
        log_error("%s: no layer with geometry", gpkg);
        rc = -1;
    }
    return rc;
}

/* ---- writing */

/* An output file: its name and the tmp name it is written under. */
typedef struct {
    char final[1200], tmp[1210];
} qgs_out;

/* Writes text to o->tmp. 0, or -1 after log_error. */
static int qgs_write_tmp(qgs_out *o, const char *text) {
    snprintf(o->tmp, sizeof o->tmp, "%s.tmp", o->final);
    if (!text) {
        log_error("%s: out of memory", o->final);
        return -1;
    }
    FILE *f = fopen(o->tmp, "w");
    int bad = !f || fputs(text, f) < 0;
    if (f && fclose(f) != 0) bad = 1;
    if (bad) {
        log_error("%s: cannot write: %s", o->tmp, strerror(errno));
        remove(o->tmp);
        return -1;
    }
    return 0;
}

/* Renames the n tmp files into place, in order (the project last). A name taken by something
 * other than a plain file is refused before anything is renamed, so that the files change all
 * together; on a failure the tmp files not yet renamed are removed. 0 or -1 after log_error. */
static int qgs_commit(qgs_out *out, size_t n) {
    for (size_t i = 0; i < n; i++) {
        struct stat st;
        if (lstat(out[i].final, &st) == 0 && !S_ISREG(st.st_mode)) {
            log_error("%s: exists and is not a plain file; nothing written", out[i].final);
            for (size_t k = 0; k < n; k++) remove(out[k].tmp);
            return -1;
        }
    }
    for (size_t i = 0; i < n; i++)
        if (rename(out[i].tmp, out[i].final) != 0) {
            log_error("%s: cannot rename %s over it: %s", out[i].final, out[i].tmp, strerror(errno));
            for (size_t k = i; k < n; k++) remove(out[k].tmp);
            return -1;
        }
    return 0;
}

/* The summary line of a map's style: its renderer, its ramp's range and where that came from. */
static void qgs_log_map(const qgs_raster *r, const char *qml) {
    if (r->look->render == QGS_HILLSHADE)
        log_info("%s: hillshade (azimuth 315, altitude 45 degrees)", qml);
    else if (r->look->render == QGS_PALETTE)
        log_info("%s: %zu classes with the colours and names of the file", qml, r->ncls);
    else if (r->empty)
        log_info("%s: %s ramp; no cell has a value", qml, r->look->ramp->name);
    else
        log_info("%s: %s ramp from %.4g to %.4g%s%s (%s statistics)", qml, r->look->ramp->name,
                 r->look->from_zero && r->min > 0 ? 0 : r->min, r->max, r->unit[0] ? " " : "",
                 r->unit, r->stored ? "the file's" : "computed");
}

/* The styles (MAPS/STEM.qml) and the project written under tmp names, then renamed. */
static int qgs_write(const qgs_options *o, const char *title, const qgs_raster *r, size_t nr,
                     const qgs_vector *v, size_t nv) {
    qgs_out *out = calloc(nr + 1, sizeof *out);
    CPLXMLNode **styles = calloc(nr + 1, sizeof *styles);
    size_t n = 0;
    int rc = out && styles ? 0 : -1;
    if (rc < 0) log_error("%s: out of memory", o->output);
    for (size_t i = 0; rc == 0 && i < nr; i++) {
        styles[i] = qgs_raster_style(&r[i]);
        snprintf(out[n].final, sizeof out[n].final, "%s/%s.qml", o->maps, r[i].stem);
        char *doc = styles[i] ? qml_document(styles[i]) : NULL;
        rc = qgs_write_tmp(&out[n], doc);
        free(doc);
        n += rc == 0;
    }
    if (rc == 0) {
        qgs_project_in p = {title, r, nr, v, nv, styles};
        CPLXMLNode *q = qgs_project(&p);
        char *doc = q ? qml_document(q) : NULL;
        snprintf(out[n].final, sizeof out[n].final, "%s", o->output);
        rc = qgs_write_tmp(&out[n], doc);
        n += rc == 0;
        free(doc);
        if (q) CPLDestroyXMLNode(q);
    }
    if (rc == 0) rc = qgs_commit(out, n);
    else
        for (size_t k = 0; k < n; k++) remove(out[k].tmp);
    for (size_t i = 0; rc == 0 && i < nr; i++) qgs_log_map(&r[i], out[i].final);
    for (size_t i = 0; styles && i < nr; i++)
        if (styles[i]) CPLDestroyXMLNode(styles[i]);
    free(styles);
    free(out);
    return rc;
}

int qgs_run(const qgs_options *o) {
    GDALAllRegister();
    CPLPushErrorHandler(qgs_cpl_handler);
    qgs_raster *r = NULL;
    qgs_vector *v = NULL;
    size_t nr = 0, nv = 0;
    int rc = -1;
    char *dir = qgs_project_dir(o->output);
    if (!dir || qgs_read_maps(o->maps, &r, &nr) < 0) goto out;
    for (size_t i = 0; i < nr; i++)
        if (qgs_source(dir, r[i].path, r[i].source, sizeof r[i].source) < 0) goto out;
    if (o->damage && qgs_read_damage(o->damage, dir, &v, &nv) < 0) goto out;
    const char *title = o->title ? o->title : CPLGetFilename(dir);
    if (qgs_write(o, title, r, nr, v, nv) < 0) goto out;
    log_info("%s: project '%s': %zu maps%s, %zu damage layer%s, sources relative to %s",
             o->output, title, nr, nr && r[nr - 1].look->render == QGS_HILLSHADE
                                        ? " (the terrain's hillshade among them)" : "",
             nv, nv == 1 ? "" : "s", dir);
    rc = 0;
out:
    for (size_t i = 0; i < nr; i++) qgs_raster_free(&r[i]);
    for (size_t i = 0; i < nv; i++) qgs_vector_free(&v[i]);
    free(r);
    free(v);
    free(dir);
    CPLPopErrorHandler();
    return rc;
}
