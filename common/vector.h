/* vector: features of an OGR vector file (GeoJSON, GPKG, Shapefile, ...) in a target CRS, and
 * their footprint on a terrain grid.
 *
 * vec_read() opens the file's first layer, clones every feature and transforms its geometry to
 * the target CRS (OCTNewCoordinateTransformation, traditional GIS axis order: x = easting). A
 * layer without a CRS is taken to be in the target CRS, with a warning naming the file. Errors
 * (file missing or unreadable, no layer, an empty layer, a feature without geometry, a CRS that
 * cannot be transformed) name the file and the feature.
 *
 * Footprints: vec_rasterize() marks the cells whose centre lies inside a polygon feature (holes
 * excluded, the parts of a MultiPolygon united; GDALRasterizeGeometries without ALL_TOUCHED); a
 * line feature marks the cells whose centre lies inside its buffer of width/2 (GEOS, round caps
 * and joins); a point the cell that holds it (ter_cell_of). A centre on an edge belongs to the
 * side east of it, or north of it on an east-west edge, so polygons that share an edge share no
 * cell, and a band 2 cells wide along a row of centres covers 2 rows. */
#ifndef SPATE_VECTOR_H
#define SPATE_VECTOR_H

#include <stddef.h>
#include <stdint.h>

#include "terrain.h"

enum vec_type { VEC_POINT = 1, VEC_LINE = 2, VEC_POLYGON = 3 };

typedef struct {
    void *feat;          /* OGRFeatureH (owned), geometry already in the target CRS */
    int type;            /* enum vec_type of its geometry (Multi* count as their base type) */
    long fid;
} vec_feature;

typedef struct {
    char path[1024];
    size_t n;
    vec_feature *f;
} vec_layer;

/* Reads every feature of the first layer of `path`, transformed to target_wkt. 0 or -1. */
int vec_read(const char *path, const char *target_wkt, vec_layer *L);
void vec_free(vec_layer *L);

/* Feature i's attribute `field` as a number: 1 found (into *v), 0 the layer has no such field,
 * -1 the value is empty or not a number (log_error names file, feature and field). */
int vec_attr_f64(const vec_layer *L, size_t i, const char *field, double *v);
/* As a string (truncated to cap): 1 found, 0 no such field. */
int vec_attr_str(const vec_layer *L, size_t i, const char *field, char *buf, size_t cap);
/* The names of feature i's fields, comma separated ("none" without any), for messages about an
 * unknown attribute. */
void vec_fields(const vec_layer *L, size_t i, char *buf, size_t cap);
/* The feature's name: the "name" or "id" attribute when present, else "#<fid>". */
void vec_name(const vec_layer *L, size_t i, char *buf, size_t cap);
/* The same for messages: the attribute in quotes ('north'), or "#<fid>". */
void vec_label(const vec_layer *L, size_t i, char *buf, size_t cap);

/* Marks the footprint of feature i on g: mask[r * nx + c] = value for each covered cell.
 * line_width (m) is used for line features only (> 0 required for them). Returns the number of
 * cells marked (0 when the feature lies outside the grid), or -1 after log_error. */
long vec_rasterize(const vec_layer *L, size_t i, double line_width, const ter_grid *g,
                   uint8_t *mask, uint8_t value);

/* The cells whose centres may lie in feature i's footprint: rows [w[0], w[1]) x columns
 * [w[2], w[3]) of g, the cells of its bounding box. 1, or 0 when the box misses the grid. */
int vec_feature_window(const vec_layer *L, size_t i, const ter_grid *g, size_t w[4]);

/* Bounding box (target CRS) of feature i: env = xmin xmax ymin ymax (OGR order). */
void vec_envelope(const vec_layer *L, size_t i, double env[4]);
/* Map distance from (X, Y) to feature i's geometry (OGR_G_Distance: 0 inside a polygon, -1 when
 * GEOS fails). */
double vec_distance(const vec_layer *L, size_t i, double X, double Y);

/* The segments of feature i (every linestring or ring; a point gives one zero-length segment):
 * *xy gets 4 doubles per segment (x0 y0 x1 y1, target CRS), malloc'ed. Returns the count, or -1
 * after log_error. */
long vec_segments(const vec_layer *L, size_t i, double **xy);
/* The first point of feature i; xyz[2] is NaN for a 2D geometry. */
void vec_point_xyz(const vec_layer *L, size_t i, double xyz[3]);

#endif
