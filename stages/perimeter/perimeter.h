/* spate-perimeter: the fixed frontiers of a georeferenced study as boundary faces (3D): the
 * terrain surface, closing walls along NODATA, and structures read from meshes with Assimp.
 *
 * Every coordinate is local (map coordinates minus the terrain's origin) and computed in double.
 * Stored orientation is made consistent although the solver re-orients faces itself: terrain
 * faces have upward normals, walls face the terrain they close, structure faces point out of
 * their mesh (into the fluid). Face groups: 0 terrain, 1 NODATA walls, 2 + i structure i. */
#ifndef SPATE_STAGE_PERIMETER_H
#define SPATE_STAGE_PERIMETER_H

#include <stdio.h>

#include "../../common/boundary.h"
#include "../../common/case.h"
#include "../../common/terrain.h"

#define PERIM_GROUP_TERRAIN 0
#define PERIM_GROUP_WALL 1
#define PERIM_GROUP_STRUCTURE0 2

/* What the repair of one [structure:NAME] mesh found and did. */
typedef struct {
    char name[CASE_NAME_MAX];
    char mesh[CASE_PATH_MAX];
    size_t faces_read;        /* triangles in the file (after Assimp's triangulation) */
    size_t ignored;           /* point and line primitives skipped */
    size_t degenerate;        /* removed: a repeated vertex or zero area */
    size_t duplicates;        /* removed: the same vertex set as an earlier face */
    size_t flipped;           /* faces whose stored orientation is the reverse of the file's */
    size_t open_edges;        /* edges with a single face (0 for a closed mesh) */
    size_t nonmanifold_edges; /* edges with more than two faces */
    size_t conflicts;         /* neighbours that could not be made consistent (non-orientable) */
    size_t shells;            /* connected components over shared edges */
    size_t faces;             /* faces stored */
    double volume;            /* sum over shells of |signed volume| (m3): the enclosed volume of
                               * closed shells; only an indication for open ones */
} perim_mesh_report;

typedef struct {
    size_t cells_valid;        /* non-NaN terrain cells */
    size_t terrain_faces_full; /* terrain faces without simplification */
    size_t terrain_faces;      /* terrain faces stored (after simplification) */
    size_t wall_faces;         /* NODATA wall quads */
    double wall_top;           /* local z of the wall tops (m); meaningful when wall_faces > 0 */
    int nmesh;
    perim_mesh_report mesh[CASE_MAX_STRUCTURES];
} perim_report;

/* Adds the terrain surface of grid t to b (3D, group PERIM_GROUP_TERRAIN, the given slip) and,
 * with `walls`, the NODATA walls (group PERIM_GROUP_WALL, same slip).
 *
 * Surface: one vertex at the centre of each valid cell that a face uses (local coordinates);
 * two triangles per quad of four valid neighbouring centres, split along the shorter 3D diagonal
 * (the a-c diagonal on a tie); one triangle for a quad of three valid centres. simplify > 0:
 * rectangles of at least 2 x 2 quads whose vertices all lie within `simplify` (m, vertically) of
 * the least-squares plane through the rectangle's four corners become one face (a quad when the
 * corners are coplanar to 1e-6 m, else two triangles), or a fan of triangles from an interior
 * centre when neighbouring faces have vertices on the rectangle's sides (no T-junctions: the
 * surface stays watertight). Every face is oriented with its normal up (+z).
 * Walls: a vertical quad on every surface boundary edge that faces NaN cells (edges along the
 * outer rows and columns of the grid stay open: outflow), from the terrain up to the local z
 * top = max over valid cells of max(z, level) - origin z + wall_height, facing the terrain.
 * level (ny x nx, NaN = dry) may be NULL.
 * src names the terrain's file in messages (NULL: "terrain"). Fills rep's terrain fields.
 * Returns 0, or -1 after log_error (no valid cell, no face, out of memory); b then holds partial
 * output for the caller to free. */
int perim_terrain(const ter_grid *t, const char *src, const double *level, double simplify,
                  int slip, int walls, double wall_height, boundary_set *b, perim_report *rep);

/* Reads structure s (c->structures[index]) with Assimp, places it (node transforms, then scale,
 * rotation about +z counter-clockwise in degrees, then position in map coordinates; local =
 * map - origin), repairs it (exact vertex welding, degenerate and duplicate faces removed,
 * orientation made consistent over shared edges by breadth-first search and each connected
 * shell turned outward by the sign of its signed volume) and adds its triangles to b (group
 * PERIM_GROUP_STRUCTURE0 + index, the structure's slip). Warns about open and non-manifold
 * edges, and about coordinates too large for the single precision in which Assimp reads them
 * (steps above 1 mm). Errors (-1 after log_error naming the case file, the section's line and the mesh file):
 * unreadable file (with Assimp's message), no triangle after repair, scale <= 0, a structure
 * entirely outside the terrain's extent (partly outside: a warning). rep is filled. */
int perim_structure(const case_t *c, int index, const ter_grid *t, boundary_set *b,
                    perim_mesh_report *rep);

/* Builds every frontier of case c (3D) over terrain t: perim_terrain with the case's
 * [perimeter] settings (wall_height <= 0 means 10 dx), then every [structure:NAME]; src names
 * the terrain's file in messages, level as in perim_terrain. On success b
 * is allocated (free with boundary_free); on failure (-1 after log_error) it is left empty. */
int perimeter_build(const case_t *c, const ter_grid *t, const char *src, const double *level,
                    boundary_set *b, perim_report *rep);

/* Writes b to `path` (kind "boundary", atomic) with crs_wkt and origin of t, and inputs: the
 * terrain/scene file (input_name "scene" or "terrain", input_path), the case ("case") and every
 * structure mesh ("structure:NAME"). Returns 0 or -1 after log_error (path untouched). */
int perimeter_write(const char *path, const case_t *c, const ter_grid *t, const char *input_name,
                    const char *input_path, const boundary_set *b);

/* The report as plain text, one line per item. */
void perimeter_report_print(FILE *f, const perim_report *rep);

#endif
