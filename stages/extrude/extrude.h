/* spate-extrude: the scene at t = 0 (water bodies, dig/fill regions, dams) on a terrain grid.
 *
 * Vector files are read with common/vector.h in the terrain's CRS; a feature "covers" the cells
 * whose centre lies inside it (vec_rasterize). */
#ifndef SPATE_EXTRUDE_H
#define SPATE_EXTRUDE_H

#include "../../common/case.h"
#include "../../common/scene.h"
#include "../../common/terrain.h"
#include "bathymetry.h"

/* Builds the scene of case *c (loaded, paths resolved) on terrain *t into *s (allocated here;
 * free with scene_free). t is not changed; s->t is a corrected copy of it. In this order:
 *
 * 1. [region:NAME]: every polygon sets the terrain of the cells it covers to the section's z
 *    (dig/fill; NaN cells included).
 * 2. [dam:NAME]: every feature marks s->dam = 1 on the cells it covers; line features are
 *    buffered to the section's width (default two grid cells). Dam cells stay dry.
 * 3. [water:NAME]: every polygon feature is one water body named "<NAME>/<label>" (label: the
 *    feature's "name" or "id" attribute, else its fid). Its level is the section's `level`, else
 *    the feature's `level_attribute`; with mode = flat_lake it is the lake surface found in the
 *    DEM (bathy_flat_level over the covered cells, bin lake_eps) and only the lake cells (within
 *    lake_eps of it) may be wet. With bathymetry = thalweg the bed under the flat surface is
 *    rebuilt first (bathy_thalweg, corrected to `volume` when it is > 0). The body's cells are
 *    the covered cells with a finite terrain below the level that are not dam cells; a body
 *    next to NaN cells is fine (they are walls), a polygon mostly on NaN cells is warned about.
 *    Per cell: s->level = the level, s->body = the body's index; per body (s->bodies): level,
 *    cells, area = cells x cell area, volume = sum of (level - z) x cell area.
 *
 * Errors (-1 after log_error naming the vector file, the feature, the case section and its
 * line; s is left empty): a vector file that cannot be read; a feature that is not a polygon
 * (water and regions); a feature that covers no cell ("outside the DEM", with both extents); a
 * feature without a level (unknown attribute: the message lists the layer's fields); a level
 * below the terrain everywhere in the polygon (with the lowest terrain there); two bodies on one
 * cell (naming both); bathymetry = thalweg without a thalweg; the errors of bathy_thalweg. */
int extrude_build(const case_t *c, const ter_grid *t, scene_t *s);

/* Writes s to `path` (kind "scene", atomic) with inputs = the h5f_input_line of terrain_path
 * ("terrain"), the case ("case") and every vector file ("water:NAME", "region:NAME",
 * "dam:NAME"). On failure an existing file at path is unchanged. 0 or -1 after log_error. */
int extrude_write(const case_t *c, const char *terrain_path, const scene_t *s,
                  const char *path);

/* One log_info line per body: name, cells, area (m2), volume (m3), level (m). */
void extrude_report(const scene_t *s);

#endif
