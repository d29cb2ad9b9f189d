/* spate-particles: fluid particles on a lattice inside the case's water blocks, and the case's
 * walls as boundary faces. */
#ifndef SPATE_STAGE_PARTICLES_H
#define SPATE_STAGE_PARTICLES_H

#include "boundary.h"
#include "case.h"
#include "part.h"
#include "scene.h"

/* Builds the initial particle set and the boundary faces of case *c (already loaded) in memory.
 *
 * Particles: for each [block:NAME], a lattice of spacing dx at lo + (i + 0.5) dx on every axis,
 * round((hi - lo)/dx) points per axis (a warning when (hi - lo)/dx is not within 1e-6 of an
 * integer); points of a later block inside an earlier block (closed box) are dropped. The state
 * is hydrostatic: p = rho0 |g_vert| (level - z_vert), clamped >= 0 (vertical axis y in 2D, z in
 * 3D), rho from the EOS (linear: rho0 + p/c0^2; tait: rho0 (1 + p/B)^(1/7), B = c0^2 rho0 / 7)
 * with c0 = case_sound_speed(c), mass = rho dx^dim, velocity = the block's, id 0..n-1, kind
 * PART_FLUID; ps->dx = dx, ps->h = h_over_dx dx.
 *
 * Faces: a polyline gives its consecutive segments (2D); a box its 4 sides (2D) or 6 quads (3D)
 * less the open ones; a face one triangle or planar convex quad (3D). Each face takes the wall's
 * slip and velocity and group = the wall's index in c->walls; only used vertices are stored.
 *
 * Errors (returned as -1 after log_error naming the case file, the section and its line): a block
 * with no particles, a case without blocks, a block outside the tank (outside the bounding box
 * of all wall vertices on a non-periodic axis, beyond 1e-9 m; outside a periodic range or the
 * [domain] box; or cut through its interior by a wall face), no walls unless every axis is
 * periodic or a [domain] box is given, degenerate walls (zero-length segment, collinear or
 * non-planar or non-convex face, a box with every side open), c0 'auto' that cannot be
 * derived, more than INT32_MAX particles, out of memory.
 *
 * On success ps and b are allocated (the caller frees them with part_free / boundary_free); on
 * failure they are left empty (freed). */
int particles_build(const case_t *c, part_set *ps, boundary_set *b);

/* Writes ps to `ppath` (kind "particles") and b to `bpath` (kind "boundary"), both with
 * inputs = the case file's h5f_input_line (name "case"). Both are written to temporary files
 * first and only then renamed over the real names, so on any failure neither real file has
 * changed (except for a failed final rename of the boundary, which is reported). ppath and
 * bpath must differ. Returns 0 or -1 after log_error. */
int particles_write(const case_t *c, const part_set *ps, const boundary_set *b, const char *ppath,
                    const char *bpath);

/* Hydrostatic state at `depth` below the free surface: p = rho0 gv depth (>= 0) and rho from the
 * case's EOS (linear: rho0 + p/c0^2; tait: rho0 (1 + p/B)^(1/7), B = c0^2 rho0 / 7). */
void particles_hydrostatic(const case_t *c, double c0, double depth, double gv, double *p,
                           double *rho);

/* Terrain studies (terrain.c): fills every water body of scene *sc with particles, on the
 * lattice x = (i + 0.5) dx, y = (j + 0.5) dx (local coordinates) over the wet cells; a column
 * of depth D = level - zt over the terrain face under it (zt: group 0 faces of *b, the boundary
 * from spate-perimeter) holds round(D / dx) layers z = zt + (k + 0.5) dx, less the points inside
 * a structure (groups >= 2, by the parity of the faces above them) and the points closer than
 * dx/2 to a wall or structure face or dx/4 to a terrain face. State: hydrostatic below the
 * column's discrete surface zt + round(D / dx) dx, at rest. Sets c->water_column to the scene's deepest
 * column (so c0 = auto accounts for it) and logs each body's particle volume against the scene's.
 * Errors (-1 after log_error): no water body, no particle fits, too many, out of memory. */
/* Refuses (error naming the case file and `what`, the water that makes them) an estimated count
 * of particles at dx that the ids cannot number, or that the solver could not hold in this
 * machine's memory (PARTICLES_SOLVER_BYTES each, measured), before anything is allocated.
 * 0, or -1 after log_error. */
#define PARTICLES_SOLVER_BYTES 320.0
int particles_fit(const case_t *c, const char *what, double count);

int particles_build_terrain(case_t *c, const scene_t *sc, const boundary_set *b, part_set *ps);

/* Writes the terrain study's particles to ppath (kind "particles", atomic) with the scene's CRS
 * and origin, inputs case + scene + boundary, and the attribute water_column (m) on /particles
 * that the solver's c0 = auto reads. 0 or -1 after log_error. */
int particles_write_terrain(const case_t *c, const scene_t *sc, const part_set *ps,
                            const char *ppath, const char *scene_path, const char *bnd_path);

#endif
