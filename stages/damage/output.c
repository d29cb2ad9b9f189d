/* output: the CSV tables, the GPKG copy of the asset layers and the one-page summary of
 * spate-damage (see damage.h and docs/file-formats.md, "spate-damage outputs"). Each writer
 * writes the tmp path it is given; damage.c renames. */
#include <cpl_conv.h>
#include <cpl_error.h>
#include <errno.h>
#include <gdal.h>
#include <math.h>
#include <ogr_api.h>
#include <ogr_srs_api.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../common/log.h"
#include "damage.h"

/* ---- CSV helpers */

static FILE *dmg_open(const char *tmp) {
    FILE *f = fopen(tmp, "w");
    if (!f) log_error("%s: cannot write: %s", tmp, strerror(errno));
    return f;
}

static int dmg_close(FILE *f, const char *tmp) {
    int bad = ferror(f);
    if (fclose(f) != 0 || bad) {
        log_error("%s: cannot write: %s", tmp, strerror(errno));
        return -1;
    }
    return 0;
}

/* A text field, quoted when it holds a comma, a quote or a line break (RFC 4180). */
static void dmg_str(FILE *f, const char *s) {
    if (!strpbrk(s, ",\"\n\r")) {
        fputs(s, f);
        return;
    }
    fputc('"', f);
    for (; *s; s++) {
        if (*s == '"') fputc('"', f);
        fputc(*s, f);
    }
    fputc('"', f);
}

/* ",value" with fmt, or "," alone for NaN. */
static void dmg_num(FILE *f, const char *fmt, double v) {
    fputc(',', f);
    if (!isnan(v)) fprintf(f, fmt, v);
}

/* The CSV files are plain tables a CSV reader takes as they are: the header first, a unit in
 * every name that has one (_m, _m2, _s), dimensionless columns named for what they hold (_prob,
 * _frac; 0/1 flags and counts by their meaning), amounts of money with a currency column. The
 * model's parameters and the curves' source are in summary.md. */

int dmg_write_sub_csv(const dmg_study *st, const char *tmp) {
    FILE *f = dmg_open(tmp);
    if (!f) return -1;
    fprintf(f, "time_s,id,type,value,currency,area_m2,y_m,y_max_m,pos_prob,out_of_service,eot_s,"
               "vu_frac,damage\n");
    for (size_t i = 0; i < st->subs.n; i++) {
        const dmg_sub *s = &st->sub[i];
        for (size_t k = 0; k < st->g->nt; k++) {
            fprintf(f, "%.3f,", st->g->time[k]);
            dmg_str(f, s->label);
            fprintf(f, ",%s,%.2f,", dmg_sub_type_names[s->type], s->value);
            dmg_str(f, st->sub_currency);
            fprintf(f, ",%.2f", s->area);
            dmg_num(f, "%.4f", s->y[k]);
            fprintf(f, ",%.4f,%.4f,%d,%.3f,%.6f,%.2f\n", s->ymax[k], s->pos[k], s->eos[k],
                    s->eot[k], s->vu[k], s->damage[k]);
        }
    }
    return dmg_close(f, tmp);
}

int dmg_write_sub_summary_csv(const dmg_study *st, const char *tmp) {
    FILE *f = dmg_open(tmp);
    if (!f) return -1;
    fprintf(f, "id,type,value,currency,area_m2,n_cells,y_max_m,t_y_max_s,vu_frac,damage,"
               "n_outages,out_from_s,restored_s,out_at_end,eot_s,y_peak_m,pos_peak_prob,"
               "vu_peak_frac,damage_peak\n");
    for (size_t i = 0; i < st->subs.n; i++) {
        const dmg_sub *s = &st->sub[i];
        const dmg_sub_result *r = &s->r;
        dmg_str(f, s->label);
        fprintf(f, ",%s,%.2f,", dmg_sub_type_names[s->type], s->value);
        dmg_str(f, st->sub_currency);
        fprintf(f, ",%.2f,%zu", s->area, s->ncells);
        dmg_num(f, "%.4f", r->ymax);
        dmg_num(f, "%.3f", r->t_ymax);
        fprintf(f, ",%.6f,%.2f,%d", r->vu, r->damage, r->outages);
        dmg_num(f, "%.3f", r->out_from);
        dmg_num(f, "%.3f", r->restored);
        fprintf(f, ",%d", r->out_at_end);
        dmg_num(f, "%.3f", r->eot);
        dmg_num(f, "%.4f", s->y_peak);
        fprintf(f, ",%.4f,%.6f,%.2f\n", s->pos_peak, s->vu_peak, s->damage_peak);
    }
    return dmg_close(f, tmp);
}

int dmg_write_bld_csv(const dmg_study *st, const char *tmp) {
    FILE *f = dmg_open(tmp);
    if (!f) return -1;
    char cur[160];
    snprintf(cur, sizeof cur, "%s %s", st->curves.currency, st->curves.price_year);
    fprintf(f, "id,class,area_m2,n_cells,depth_mean_m,depth_max_m,damage_frac,max_damage_per_m2,"
               "damage,currency\n");
    for (size_t i = 0; i < st->blds.n; i++) {
        const dmg_bld *b = &st->bld[i];
        dmg_str(f, b->label);
        fputc(',', f);
        dmg_str(f, b->cls);
        fprintf(f, ",%.2f,%zu", b->area, b->ncells);
        dmg_num(f, "%.4f", b->depth_mean);
        dmg_num(f, "%.4f", b->depth_max);
        fprintf(f, ",%.6f", b->frac);
        dmg_num(f, "%.2f", b->max_m2);
        dmg_num(f, "%.2f", b->damage);
        fputc(',', f);
        dmg_str(f, cur);
        fputc('\n', f);
    }
    return dmg_close(f, tmp);
}

/* ---- GPKG */

enum { DMG_REAL, DMG_INT, DMG_STR };
typedef struct {
    const char *name;
    int type;
} dmg_field;

static const dmg_field dmg_sub_fields[] = {
    {"dmg_type", DMG_STR},   {"dmg_value", DMG_REAL},   {"area_m2", DMG_REAL},
    {"n_cells", DMG_INT},    {"y_max_m", DMG_REAL},     {"t_y_max_s", DMG_REAL},
    {"vu", DMG_REAL},        {"damage", DMG_REAL},      {"outages", DMG_INT},
    {"out_from_s", DMG_REAL}, {"restored_s", DMG_REAL}, {"eot_s", DMG_REAL},
    {"y_peak_m", DMG_REAL},  {"vu_peak", DMG_REAL},     {"dmg_peak", DMG_REAL},
    {"currency", DMG_STR},
};
static const dmg_field dmg_bld_fields[] = {
    {"dmg_class", DMG_STR}, {"area_m2", DMG_REAL},  {"n_cells", DMG_INT},
    {"depth_m", DMG_REAL},  {"depth_max_m", DMG_REAL}, {"fraction", DMG_REAL},
    {"max_dmg_m2", DMG_REAL}, {"damage", DMG_REAL}, {"currency", DMG_STR},
};
#define DMG_NSUBF (sizeof dmg_sub_fields / sizeof dmg_sub_fields[0])
#define DMG_NBLDF (sizeof dmg_bld_fields / sizeof dmg_bld_fields[0])

/* A value of an added field: a number (NaN = null) or a string. */
typedef struct {
    double v;
    const char *s;
} dmg_value;

static void dmg_sub_values(const dmg_study *st, size_t i, dmg_value *v) {
    const dmg_sub *s = &st->sub[i];
    const dmg_sub_result *r = &s->r;
    double num[DMG_NSUBF] = {0,         s->value,   s->area,     (double)s->ncells,
                             r->ymax,   r->t_ymax,  r->vu,       r->damage,
                             r->outages, r->out_from, r->restored, r->eot,
                             s->y_peak, s->vu_peak, s->damage_peak, 0};
    for (size_t k = 0; k < DMG_NSUBF; k++) v[k] = (dmg_value){num[k], NULL};
    v[0].s = dmg_sub_type_names[s->type];
    v[DMG_NSUBF - 1].s = st->sub_currency;
}

static void dmg_bld_values(const dmg_study *st, size_t i, dmg_value *v, char *cur, size_t cap) {
    const dmg_bld *b = &st->bld[i];
    double num[DMG_NBLDF] = {0, b->area, (double)b->ncells, b->depth_mean, b->depth_max,
                             b->frac, b->max_m2, b->damage, 0};
    for (size_t k = 0; k < DMG_NBLDF; k++) v[k] = (dmg_value){num[k], NULL};
    v[0].s = b->cls;
    snprintf(cur, cap, "%s %s", st->curves.currency, st->curves.price_year);
    v[DMG_NBLDF - 1].s = cur;
}

/* GDAL errors are recorded for the message; warnings go to log_warn. */
static void dmg_cpl_handler(CPLErr cls, CPLErrorNum num, const char *msg) {
    (void)num;
    if (cls == CE_Warning) log_warn("GDAL: %s", msg);
}

/* The geometry type of the layer: the features' common type, else any geometry. */
static OGRwkbGeometryType dmg_geom_type(const vec_layer *L) {
    OGRwkbGeometryType t = wkbUnknown;
    for (size_t i = 0; i < L->n; i++) {
        OGRGeometryH g = OGR_F_GetGeometryRef((OGRFeatureH)L->f[i].feat);
        OGRwkbGeometryType gi = OGR_G_GetGeometryType(g);
        if (i == 0) t = gi;
        else if (gi != t) return wkbUnknown;
    }
    return t;
}

/* The layer's fields: the source's, then the added ones (an added name that the source
 * already has replaces its values, with a warning). idx[k] gets the added field k's index. */
static int dmg_layer_fields(OGRLayerH lay, const vec_layer *L, const dmg_field *add, size_t nadd,
                            int *idx) {
    OGRFeatureDefnH src = OGR_F_GetDefnRef((OGRFeatureH)L->f[0].feat);
    for (int k = 0; k < OGR_FD_GetFieldCount(src); k++)
        if (OGR_L_CreateField(lay, OGR_FD_GetFieldDefn(src, k), 1) != OGRERR_NONE) return -1;
    static const OGRFieldType types[3] = {OFTReal, OFTInteger, OFTString};
    for (size_t k = 0; k < nadd; k++) {
        int have = OGR_FD_GetFieldIndex(src, add[k].name);
        if (have >= 0) {
            log_warn("%s: the field '%s' is replaced by spate-damage's in assets.gpkg", L->path,
                     add[k].name);
            continue;
        }
        OGRFieldDefnH fd = OGR_Fld_Create(add[k].name, types[add[k].type]);
        OGRErr e = OGR_L_CreateField(lay, fd, 1);
        OGR_Fld_Destroy(fd);
        if (e != OGRERR_NONE) return -1;
    }
    OGRFeatureDefnH dst = OGR_L_GetLayerDefn(lay);
    for (size_t k = 0; k < nadd; k++) idx[k] = OGR_FD_GetFieldIndex(dst, add[k].name);
    return 0;
}

static int dmg_set(OGRFeatureH f, int k, int type, dmg_value v) {
    if (k < 0) return -1;
    if (type == DMG_STR) OGR_F_SetFieldString(f, k, v.s);
    else if (isnan(v.v)) OGR_F_SetFieldNull(f, k);
    else if (type == DMG_INT) OGR_F_SetFieldInteger(f, k, (int)v.v);
    else OGR_F_SetFieldDouble(f, k, v.v);
    return 0;
}

/* One layer of the GPKG: the features of L with the added fields. 0 or -1. */
static int dmg_gpkg_layer(GDALDatasetH ds, const char *name, const char *wkt, const vec_layer *L,
                          const dmg_study *st, int subs) {
    const dmg_field *add = subs ? dmg_sub_fields : dmg_bld_fields;
    size_t nadd = subs ? DMG_NSUBF : DMG_NBLDF;
    OGRSpatialReferenceH srs = wkt && *wkt ? OSRNewSpatialReference(wkt) : NULL;
    /* a source field named fid would clash with the GPKG's own FID column */
    OGRFeatureDefnH src = OGR_F_GetDefnRef((OGRFeatureH)L->f[0].feat);
    char *opts[] = {"FID=gpkg_fid", NULL};
    int clash = OGR_FD_GetFieldIndex(src, "fid") >= 0;
    OGRLayerH lay = GDALDatasetCreateLayer(ds, name, srs, dmg_geom_type(L), clash ? opts : NULL);
    if (srs) OSRDestroySpatialReference(srs);
    int idx[DMG_NSUBF > DMG_NBLDF ? DMG_NSUBF : DMG_NBLDF];
    if (!lay || dmg_layer_fields(lay, L, add, nadd, idx) < 0) return -1;
    if (GDALDatasetStartTransaction(ds, 0) != OGRERR_NONE) return -1;
    dmg_value v[DMG_NSUBF > DMG_NBLDF ? DMG_NSUBF : DMG_NBLDF];
    char cur[128];
    int rc = 0;
    for (size_t i = 0; rc == 0 && i < L->n; i++) {
        OGRFeatureH f = OGR_F_Create(OGR_L_GetLayerDefn(lay));
        rc = OGR_F_SetFrom(f, (OGRFeatureH)L->f[i].feat, 1) == OGRERR_NONE ? 0 : -1;
        OGR_F_SetFID(f, OGRNullFID);
        if (subs) dmg_sub_values(st, i, v);
        else dmg_bld_values(st, i, v, cur, sizeof cur);
        for (size_t k = 0; rc == 0 && k < nadd; k++) rc = dmg_set(f, idx[k], add[k].type, v[k]);
        if (rc == 0 && OGR_L_CreateFeature(lay, f) != OGRERR_NONE) rc = -1;
        OGR_F_Destroy(f);
    }
    if (rc == 0 && GDALDatasetCommitTransaction(ds) != OGRERR_NONE) rc = -1;
    return rc;
}

/* QGIS's table of layer styles in a GeoPackage, with the columns QGIS 3.22 creates
 * (QgsOgrProviderMetadata::saveStyle): QGIS opens a layer with the style its row marks
 * useAsDefault. */
#define DMG_STYLES_TABLE "layer_styles"
static const struct {
    const char *name;
    OGRFieldType type;
    int width;
} dmg_style_cols[] = {
    {"f_table_catalog", OFTString, 256}, {"f_table_schema", OFTString, 256},
    {"f_table_name", OFTString, 256},    {"f_geometry_column", OFTString, 256},
    {"styleName", OFTString, 30},        {"styleQML", OFTString, 0},
    {"styleSLD", OFTString, 0},          {"useAsDefault", OFTInteger, 0},
    {"description", OFTString, 0},       {"owner", OFTString, 30},
    {"ui", OFTString, 30},               {"update_time", OFTDateTime, 0},
};
#define DMG_NSTYLECOLS (sizeof dmg_style_cols / sizeof dmg_style_cols[0])

/* The (empty) layer_styles table in ds; NULL when OGR cannot make it. */
static OGRLayerH dmg_styles_table(GDALDatasetH ds) {
    char *opts[] = {"FID=id", NULL};
    OGRLayerH t = GDALDatasetCreateLayer(ds, DMG_STYLES_TABLE, NULL, wkbNone, opts);
    for (size_t k = 0; t && k < DMG_NSTYLECOLS; k++) {
        OGRFieldDefnH fd = OGR_Fld_Create(dmg_style_cols[k].name, dmg_style_cols[k].type);
        OGR_Fld_SetWidth(fd, dmg_style_cols[k].width);
        if (dmg_style_cols[k].type == OFTInteger) OGR_Fld_SetSubType(fd, OFSTBoolean);
        if (dmg_style_cols[k].type == OFTDateTime) OGR_Fld_SetDefault(fd, "CURRENT_TIMESTAMP");
        OGRErr e = OGR_L_CreateField(t, fd, 1);
        OGR_Fld_Destroy(fd);
        if (e != OGRERR_NONE) return NULL;
    }
    return t;
}

/* The row of layer `name` (its geometry column geom): the default style, QML qml. 0 or -1. */
static int dmg_style_row(OGRLayerH t, const char *name, const char *geom, const char *qml) {
    OGRFeatureH f = OGR_F_Create(OGR_L_GetLayerDefn(t));
    /* the text columns, in dmg_style_cols' order (NULL: left null; update_time its default) */
    const char *text[] = {"", "", name, geom, "spate-damage", qml, NULL, NULL,
                          "damage graduated in classes of equal width (spate-damage)", ""};
    for (int k = 0; k < 10; k++)
        if (text[k]) OGR_F_SetFieldString(f, k, text[k]);
    OGR_F_SetFieldInteger(f, 7, 1); /* useAsDefault */
    int rc = OGR_L_CreateFeature(t, f) == OGRERR_NONE ? 0 : -1;
    OGR_F_Destroy(f);
    return rc;
}

/* The layer_styles table with a default style for each layer of the GPKG. 0 or -1. */
static int dmg_gpkg_styles(GDALDatasetH ds, const dmg_study *st) {
    OGRLayerH t = dmg_styles_table(ds);
    if (!t || GDALDatasetStartTransaction(ds, 0) != OGRERR_NONE) return -1;
    int rc = 0;
    for (int subs = 1; rc == 0 && subs >= 0; subs--) {
        const char *name = subs ? "substations" : "buildings";
        OGRLayerH lay = (subs ? st->subs.n : st->blds.n) ? GDALDatasetGetLayerByName(ds, name)
                                                          : NULL;
        if (!lay) continue;
        char *qml = dmg_style_qml(st, subs);
        rc = qml ? dmg_style_row(t, name, OGR_L_GetGeometryColumn(lay), qml) : -1;
        free(qml);
    }
    if (rc == 0 && GDALDatasetCommitTransaction(ds) != OGRERR_NONE) rc = -1;
    return rc;
}

int dmg_write_gpkg(const dmg_study *st, const char *tmp) {
    GDALAllRegister();
    GDALDriverH drv = GDALGetDriverByName("GPKG");
    if (!drv) {
        log_error("%s: GDAL has no GPKG driver", tmp);
        return -1;
    }
    CPLPushErrorHandler(dmg_cpl_handler);
    CPLErrorReset();
    remove(tmp);
    GDALDatasetH ds = GDALCreate(drv, tmp, 0, 0, 0, GDT_Unknown, NULL);
    int rc = ds ? 0 : -1;
    if (rc == 0 && st->subs.n)
        rc = dmg_gpkg_layer(ds, "substations", st->g->crs_wkt, &st->subs, st, 1);
    if (rc == 0 && st->blds.n)
        rc = dmg_gpkg_layer(ds, "buildings", st->g->crs_wkt, &st->blds, st, 0);
    if (rc == 0) rc = dmg_gpkg_styles(ds, st);
    if (ds) GDALClose(ds);
    if (rc == 0 && CPLGetLastErrorType() == CE_Failure) rc = -1;
    if (rc < 0) {
        const char *m = CPLGetLastErrorMsg();
        log_error("%s: cannot write the GPKG%s%s", tmp, *m ? ": " : "", m);
        remove(tmp);
    }
    CPLPopErrorHandler();
    return rc;
}

/* ---- summary.md */

/* "1234 s (0:20:34)" */
static void dmg_time(FILE *f, double t) {
    if (isnan(t)) {
        fputs("-", f);
        return;
    }
    long s = lround(t);
    fprintf(f, "%.0f s (%ld:%02ld:%02ld)", t, s / 3600, (s / 60) % 60, s % 60);
}

static int dmg_cmp_desc(const void *a, const void *b, const double *key) {
    double x = key[*(const size_t *)a], y = key[*(const size_t *)b];
    x = isnan(x) ? -1 : x;
    y = isnan(y) ? -1 : y;
    return (x < y) - (x > y);
}

/* Indices 0..n-1 sorted by key, largest first (NaN last); insertion sort (n is small enough
 * for a summary, and qsort has no context argument in C11). */
static size_t *dmg_order(const double *key, size_t n) {
    size_t *o = malloc((n ? n : 1) * sizeof *o);
    if (!o) return NULL;
    for (size_t i = 0; i < n; i++) {
        size_t j = i;
        o[j] = i;
        while (j > 0 && dmg_cmp_desc(&o[j - 1], &o[j], key) > 0) {
            size_t t = o[j - 1];
            o[j - 1] = o[j];
            o[j] = t;
            j--;
        }
    }
    return o;
}

#define DMG_WORST 5

static void dmg_md_substations(FILE *f, const dmg_study *st, const size_t *order) {
    const dmg_sub_model *m = &st->model;
    size_t n = st->subs.n, nout = 0, nwet = 0;
    double tot = 0;
    for (size_t i = 0; i < n; i++) {
        nout += !isnan(st->sub[i].r.out_from);
        nwet += st->sub[i].r.ymax > 0;
        tot += st->sub[i].r.damage;
    }
    fprintf(f, "## Substations\n\n%zu substation%s (%s), %zu flooded, **%zu out of service**; "
               "damage **%.0f %s**.\n\n", n, n == 1 ? "" : "s", st->subs.path, nwet, nout, tot,
            st->sub_currency);
    fprintf(f, "SPHERA's model on the area-weighted mean depth Y over the grid cells of each "
               "polygon: POS = 1 at Y >= %g m, %g Y below; outage while some POS > %g (mean "
               "depth Y > %.4g m) lies within the last %g h; back in service %g h after the last "
               "such time.%s\n\n",
            m->pos_full, m->pos_slope, m->eos_threshold, m->eos_threshold / m->pos_slope,
            m->restoration_s / 3600, m->restoration_s / 3600,
            st->g->nt ? "" : " No depth series in the grids file: outage times unknown.");
    if (nout) {
        fprintf(f, "| substation | type | out from | back in service | EOT (h) | Ymax (m) |\n"
                   "|---|---|---|---|---|---|\n");
        for (size_t i = 0; i < n; i++) {
            const dmg_sub *s = &st->sub[i];
            if (isnan(s->r.out_from)) continue;
            fprintf(f, "| %s | %s | ", s->label, dmg_sub_type_names[s->type]);
            dmg_time(f, s->r.out_from);
            fputs(" | ", f);
            dmg_time(f, s->r.restored);
            fprintf(f, "%s | %.2f | %.3f |\n", s->r.out_at_end ? " (after the run)" : "",
                    s->r.eot / 3600, s->r.ymax);
        }
        fputc('\n', f);
    }
    fprintf(f, "Worst substations:\n\n| substation | type | Ymax (m) | Vu | damage |\n"
               "|---|---|---|---|---|\n");
    for (size_t j = 0; j < n && j < DMG_WORST; j++) {
        const dmg_sub *s = &st->sub[order[j]];
        fprintf(f, "| %s | %s | %.3f | %.5f | %.0f |\n", s->label, dmg_sub_type_names[s->type],
                s->r.ymax, s->r.vu, s->r.damage);
    }
    fputc('\n', f);
}

static void dmg_md_buildings(FILE *f, const dmg_study *st, const size_t *order) {
    size_t n = st->blds.n, nwet = 0, nna = 0;
    double tot = 0;
    for (size_t i = 0; i < n; i++) {
        nwet += st->bld[i].depth_mean > 0;
        if (isnan(st->bld[i].damage)) nna++;
        else tot += st->bld[i].damage;
    }
    const char *given = st->c->damage.curves;
    fprintf(f, "## Buildings and land use\n\n%zu polygon%s (%s), %zu flooded; damage **%.0f %s "
               "%s** (curves %s%s: %s; depth = area-weighted mean of max_depth over the grid "
               "cells of each polygon, damage = fraction x maximum damage per m2 x area).", n,
            n == 1 ? "" : "s", st->blds.path, nwet, tot, st->curves.currency,
            st->curves.price_year, *given ? given : CPLGetFilename(st->curves.path),
            *given ? "" : ", spate's default", st->curves.source);
    if (nna)
        fprintf(f, " %zu polygon%s of classes without a maximum damage (NA) %s not counted.", nna,
                nna == 1 ? "" : "s", nna == 1 ? "is" : "are");
    fprintf(f, "\n\nWorst:\n\n| asset | class | depth (m) | fraction | damage |\n"
               "|---|---|---|---|---|\n");
    for (size_t j = 0; j < n && j < DMG_WORST; j++) {
        const dmg_bld *b = &st->bld[order[j]];
        fprintf(f, "| %s | %s | %.3f | %.3f | ", b->label, b->cls, b->depth_mean, b->frac);
        if (isnan(b->damage)) fputs("- |\n", f);
        else fprintf(f, "%.0f |\n", b->damage);
    }
    fputc('\n', f);
}

int dmg_write_summary_md(const dmg_study *st, const char *tmp) {
    size_t ns = st->subs.n, nb = st->blds.n;
    double *key = malloc((ns + nb + 1) * sizeof *key);
    if (!key) {
        log_error("%s: out of memory", tmp);
        return -1;
    }
    for (size_t i = 0; i < ns; i++) key[i] = st->sub[i].r.damage;
    for (size_t i = 0; i < nb; i++) key[ns + i] = st->bld[i].damage;
    size_t *os = dmg_order(key, ns), *ob = dmg_order(key + ns, nb);
    FILE *f = os && ob ? dmg_open(tmp) : NULL;
    int rc = -1;
    if (f) {
        const grd_set *g = st->g;
        fprintf(f, "# Flood damage: %s\n\nGrids %s: %zu x %zu cells of %g m", st->c->path,
                st->grids_path, g->nx, g->ny, g->gt[1]);
        if (g->nt) fprintf(f, ", %zu series times from %g s to %g s", g->nt, g->time[0],
                           g->time[g->nt - 1]);
        fputs(".\n\n", f);
        if (ns) dmg_md_substations(f, st, os);
        if (nb) dmg_md_buildings(f, st, ob);
        fputs("Tables: substations.csv (per time), substations_summary.csv, buildings.csv; "
              "layers with the damage attributes: assets.gpkg.\n", f);
        rc = dmg_close(f, tmp);
    } else if (!os || !ob) {
        log_error("%s: out of memory", tmp);
    }
    free(key);
    free(os);
    free(ob);
    return rc;
}
