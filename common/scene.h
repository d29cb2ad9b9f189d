/* scene: the terrain with its water bodies at t = 0 (kind "scene"), written by spate-extrude.
 *
 * Per cell of the terrain grid: the corrected terrain (dig/fill regions applied, bathymetry
 * reconstructed under lakes), the initial water-surface elevation, the water body, and the dam
 * mask (cells where a dam stands at t = 0: dry; the dam itself is removed when the run starts).
 *
 * Layout (schema_version 1): root attributes of every spate file (crs_wkt, origin, inputs),
 * group /terrain as in terrain.h (the corrected terrain, same geotransform), group /scene with
 *   level (double, ny x nx): water-surface elevation (m), NaN where dry,
 *   body  (int32, ny x nx): water-body index 0..nbodies-1, -1 where dry,
 *   dam   (uint8, ny x nx): 1 inside a dam footprint,
 * and group /bodies with one entry per water body: datasets level (double, mean surface
 * elevation, m), volume (double, m3: sum over its cells of (level - z) x cell area), area
 * (double, m2: wet cells x cell area), cells (int32, wet cell count), and
 * attribute names (string, one name per line, "<section>/<feature>" e.g. "reservoir/0"). */
#ifndef SPATE_SCENE_H
#define SPATE_SCENE_H

#include <stddef.h>
#include <stdint.h>

#include "terrain.h"

#define SCENE_SCHEMA_VERSION 1
#define SCENE_NAME_MAX 128

typedef struct {
    char name[SCENE_NAME_MAX];
    double level, volume, area;
    int32_t cells;
} scene_body;

typedef struct {
    ter_grid t;           /* corrected terrain (owns crs_wkt, origin, geotransform) */
    double *level;        /* ny * nx, NaN = dry */
    int32_t *body;        /* ny * nx, -1 = dry */
    uint8_t *dam;         /* ny * nx */
    size_t nbodies;
    scene_body *bodies;
} scene_t;

/* Allocates level (NaN), body (-1), dam (0) for the grid already in s->t. 0 or -1. */
int scene_alloc_layers(scene_t *s);
void scene_free(scene_t *s);
/* Atomic write (kind "scene") with the given inputs text; read with kind/version check. */
int scene_write_file(const char *path, const scene_t *s, const char *inputs);
int scene_read_file(const char *path, scene_t *s);
/* Reads only the terrain group of a scene file (elevations, Manning map, CRS, origin) into t,
 * with the kind/version check; 0, or -1 after log_error (t empty). */
int scene_read_terrain(const char *path, ter_grid *t);

#endif
