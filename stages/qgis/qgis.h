/* spate-qgis: QGIS styles beside a study's maps and a QGIS project over them.
 *
 * Reads the rasters of spate-maxfields' folder with GDAL (their statistics, units, CRS, extent
 * and the hazard classes' colour table and names) and, optionally, the layers of spate-damage's
 * assets.gpkg with OGR (their style from the GeoPackage's layer_styles table, which spate-damage
 * writes). Writes MAPS/NAME.qml beside every raster it knows (QGIS loads it as the layer's
 * default style when the raster is opened by hand) and a project (.qgs, QGIS 3.22) with the
 * damage layers over the flood maps over a hillshade of the terrain, every source named by its
 * path relative to the project's folder. All files are written under tmp names and renamed only
 * when every one is complete: on any error none of them is created or changed.
 *
 * Module prefix qgs_. Files: qgis.c (the run: reading the maps and layers, writing), styles.c
 * (the raster styles), project.c (the project document). */
#ifndef SPATE_STAGE_QGIS_H
#define SPATE_STAGE_QGIS_H

#include <cpl_minixml.h>
#include <stddef.h>
#include <stdint.h>

#include "../../common/qml.h"

typedef struct {
    const char *maps;     /* spate-maxfields' output folder */
    const char *damage;   /* spate-damage's assets.gpkg; NULL = no damage layers */
    const char *output;   /* the project file to write (.qgs) */
    const char *title;    /* the project's title; NULL = the name of the project's folder */
} qgs_options;

/* The whole stage (see above). 0, or -1 after log_error naming the file and the cause; then no
 * output was created or changed. */
int qgs_run(const qgs_options *o);

/* ---- the maps (qgis.c, styles.c) */

enum qgs_render {
    QGS_HILLSHADE, /* QGIS's hillshade renderer (the terrain) */
    QGS_RAMP,      /* a colour ramp between the statistics' bounds */
    QGS_PALETTE    /* one colour and name per class, from the raster's colour table */
};

/* How a kind of map is drawn: a row of the table in qgis.c. */
typedef struct {
    const char *stem;      /* file name without .tif; ending in '_': a prefix (depth_600) */
    enum qgs_render render;
    const qml_ramp *ramp;  /* QGS_RAMP */
    int from_zero;         /* the ramp starts at 0 (a depth), not at the minimum (a time) */
    int zero_clear;        /* the value 0 (dry, not flooded) is drawn transparent */
} qgs_look;

/* One class of a paletted raster. */
typedef struct {
    int value;
    uint8_t rgba[4];
    char name[96];
} qgs_class;

/* A raster of the maps folder as GDAL reads it. */
typedef struct {
    const qgs_look *look;
    char stem[96];         /* max_depth */
    char path[1100];       /* the file as opened: MAPS/max_depth.tif */
    char source[1100];     /* its path in the project: relative to the project's folder */
    char unit[32];         /* the band's unit ("m", "s"); "" when none */
    double min, max;       /* over the cells with a value (not nodata) */
    int stored;            /* min and max are the file's stored statistics (else computed) */
    int empty;             /* no cell has a value: min = max = 0 */
    double extent[4];      /* xmin, ymin, xmax, ymax in its CRS */
    char *wkt;             /* its CRS as WKT2 (CPLFree); NULL when it has none */
    char authid[32];       /* "EPSG:32632", "" when not known */
    qgs_class *cls;        /* QGS_PALETTE: ncls classes drawn (transparent ones left out) */
    size_t ncls;
} qgs_raster;

/* The style of r: a <qgis> tree (CPLDestroyXMLNode) with its renderer, the ramp's range from
 * r's statistics. NULL when out of memory. */
CPLXMLNode *qgs_raster_style(const qgs_raster *r);

/* "NAME (UNIT)" or NAME: the layer's name in the project. */
void qgs_layer_name(const qgs_raster *r, char *buf, size_t cap);

/* ---- the damage layers (qgis.c) */

typedef struct {
    char name[128];        /* the GeoPackage layer: substations */
    char source[1300];     /* ./damage/assets.gpkg|layername=substations */
    char geom[32];         /* OGR's geometry type name: Polygon */
    char *wkt;             /* CRS (CPLFree); NULL when none */
    char authid[32];
    double extent[4];
    CPLXMLNode *style;     /* its <qgis> from layer_styles (the tree to free); NULL = none */
    const CPLXMLNode *root; /* the <qgis> element inside style */
} qgs_vector;

/* ---- the project (project.c) */

typedef struct {
    const char *title;
    const qgs_raster *r;   /* nr rasters in the table's order, the terrain among them */
    size_t nr;
    const qgs_vector *v;   /* nv damage layers, topmost first */
    size_t nv;
    CPLXMLNode *const *styles; /* styles[i]: the style of r[i] */
} qgs_project_in;

/* The project document: a <qgis> tree (CPLDestroyXMLNode), NULL when out of memory. The
 * layer tree: a group "damage" (the vector layers, shown), a group "flood maps" (one map
 * shown at a time, max_depth first), the terrain's hillshade at the bottom; the project's CRS
 * and view extent are those of the first raster. */
CPLXMLNode *qgs_project(const qgs_project_in *p);

/* A <spatialrefsys> of wkt/authid appended to parent (QGIS reads the WKT). */
void qgs_srs(CPLXMLNode *parent, const char *wkt, const char *authid);

#endif
