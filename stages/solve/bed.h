/* bed: Manning's bed roughness, the shear stress a flood's terrain or a channel's floor puts on
 * the water (bed.c).
 *
 * The law is the one the shallow-water models use (HEC-RAS 2D, TELEMAC, LISFLOOD-FP):
 *   tau = rho g n^2 |U| U / d^(1/3)
 * per column of water, U its depth-averaged horizontal velocity and d its depth. Both come
 * from the particles: their volumes m/rho and their momenta are spread onto a horizontal grid
 * of nodes 2 dx apart by linear (cloud-in-cell) weights and read back at each particle by the
 * same weights, so a uniform layer reads its depth exactly and a particle's column varies
 * smoothly as it moves. The stress is shared by the column's particles in proportion to their
 * mass, a_i = -g n^2 |U| U / d^(4/3): the force per bed area is tau whatever the velocity
 * profile. (Manning's n is a depth-averaged closure, calibrated against the mean velocity of
 * a turbulent profile that a weakly compressible SPH run with a few particles per depth does
 * not resolve; the alternative, the stress on the particles next to the bed only, leaves the
 * upper particles free to accelerate with no turbulent mixing to slow them.)
 *
 * The friction is explicit; where it would remove more than half a particle's column velocity
 * in one step (a film much thinner than dx, d^(4/3) < 2 g n^2 |U| dt) it is limited to that
 * and the evaluation counted (bed_limited, in summary.txt).
 *
 * n comes from [fluid] manning, or in a terrain study from the scene's Manning map where it has
 * a value ([terrain] manning_map). The vertical axis is the case's (y in 2D, z in 3D); the
 * columns are along it, periodic where the domain is. */
#ifndef SPATE_BED_H
#define SPATE_BED_H

#include "solver.h"

/* Set-up after the cell grid exists: nothing (s->bed stays NULL) when no column has a
 * roughness, else the node grid and each node's g n^2 (from s->terrain's Manning map, when the
 * study's terrain has one, else the case's uniform n). 0, or -1 after log_error. */
int bed_setup(solver *s);

/* Adds the bed shear's acceleration to s->a of every particle, for the state the momentum
 * pass just used (called by interact() after a pass with SOL_MOMENTUM). */
void bed_add(solver *s);

/* The evaluations the limiter capped since set-up (0 without a bed). */
long bed_limited(const solver *s);

void bed_free(solver *s);

#endif
