/* bathymetry: the bed under a lake whose DEM shows only its flat surface, by SPHERA's DEM2xyz
 * thalweg method (docs/notes/sphera-chain.md "DEM handling"), with an optional
 * correction to a known volume. */
#ifndef SPATE_EXTRUDE_BATHYMETRY_H
#define SPATE_EXTRUDE_BATHYMETRY_H

#include <stddef.h>
#include <stdint.h>

#include "../../common/terrain.h"

/* Values of the `where` mask given to bathy_thalweg(). */
enum bathy_where { BATHY_OUT = 0, BATHY_IN = 1, BATHY_DAM = 2 };

typedef struct {
    double level;        /* z_FS: the lake's free-surface elevation (m) */
    double eps;          /* lake cells: |z - level| <= eps (m), > 0 */
    double thalweg[4];   /* x0 y0 x1 y1 (map): dam toe, then the most upstream lake point */
    double volume;       /* V_in (m3): correct the bed to this volume; 0 = no correction */
} bathy_params;

typedef struct {
    size_t lake_cells;   /* cells rebuilt */
    size_t coast_cells;  /* of which on the coastline (left at the level) */
    double z_down;       /* terrain at the dam toe (m) */
    double volume_raw;   /* V of the reconstructed valley before the correction (m3) */
    double volume;       /* V after the correction (m3; = volume_raw without one) */
} bathy_result;

/* Rebuilds t->z under one lake.
 *
 * where[r * nx + c] (ny * nx) is BATHY_IN for the cells whose centre lies in the lake polygon,
 * BATHY_DAM for dam cells, BATHY_OUT elsewhere. Lake cells are BATHY_IN cells with a finite z
 * and |z - level| <= eps. The coastline is the lake cells with a 4-neighbour that is neither a
 * lake cell nor a dam cell (cells on the grid border count as coast): the dam closes the lake
 * but is not a shore, so the valley stays deep up to it.
 *
 * The thalweg r runs from A = (x0, y0), the dam toe, with z_down = the terrain of the cell
 * holding A, to B = (x1, y1) at the level. For a lake cell P at along-thalweg position s_P and
 * signed distance d_P from r, P_coast is the coastline cell on the same side with |d| >= |d_P|
 * closest to the normal of r through P (smallest |s - s_P|; ties: smallest |d|). The line
 * P-P_coast meets r at P_int, z_int = z_down + clamp(s_int / |AB|, 0, 1) (level - z_down), and
 *   z(P) = z_int + min(|P - P_int| / |P_coast - P_int|, 1) (level - z_int),
 * where the ratio equals |d_P| / |d_coast| (the three points are collinear). A cell on r gets
 * z_int at its own position; a coastline cell keeps the level.
 *
 * Volume V = sum over lake cells of (level - z) x cell area. With p->volume > 0 the bed is
 * corrected, z += (V - V_in) w / sum(w) / area with w = max(z - z_down, 0); cells pushed above
 * the level are clamped to it and the correction is repeated on the others, so V = V_in up to
 * round-off whenever 0 < V_in (a larger V_in just deepens the weighted cells).
 *
 * Errors (-1 after log_error naming `what`, e.g. "lake.geojson: feature 'north'"): a thalweg of
 * zero length, a dam toe outside the grid or on a NaN cell, z_down >= level, no lake cell, no
 * weight for the correction (every lake cell at or below z_down). t->z is changed only on
 * success. res may be NULL. */
int bathy_thalweg(ter_grid *t, const uint8_t *where, const bathy_params *p, const char *what,
                  bathy_result *res);

/* The lake surface found in the DEM (mode = flat_lake): the mean elevation of the cells in the
 * window [a, a + eps] holding the most cells with mask[i] != 0 and a finite z (a histogram of bin
 * eps placed where it counts most; ties: the lowest window). Returns 0 and *level, or -1 when no
 * masked cell has a finite z (no message: the caller names the feature). */
int bathy_flat_level(const ter_grid *t, const uint8_t *mask, double eps, double *level);

#endif
