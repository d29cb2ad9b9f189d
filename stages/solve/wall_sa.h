/* wall_sa: SA-SPH, the semi-analytic boundary method (SPHERA v9 section 2.1, eqs. 2.5-2.7;
 * the integrals are common/sabound.c's), the first implementation of the boundary-method
 * interface (wall.h). This header holds the method's state, which the solver embeds
 * (solver.h), and the declarations of wall_sa.c; the inline code of the hot loops is in
 * wall_sa_inline.h. */
#ifndef SPATE_WALL_SA_H
#define SPATE_WALL_SA_H

#include <stddef.h>
#include <stdint.h>

#include "sabound.h"

/* SA-SPH's state. Per particle, bt_of[i] points to its terms, or is NULL where no face is
 * within R (such particles pay nothing for the walls, in time or memory). */
typedef struct {
    sab_ctx sab;              /* the faces' geometry and the integral tables */
    const sab_terms **bt_of;  /* per particle: its boundary terms, NULL when no face is within R */
    sab_terms **pool;         /* refresh = 0: per thread, the terms of this step */
    uint32_t **pool_of;       /* ... and the particle of each */
    size_t *pool_cap;
    int npool;
    sab_terms *bt;            /* refresh > 0: boundary terms by particle id */
    double *bcx;              /* refresh > 0, by id: position where swept terms were computed */
    uint8_t *bcv;             /* refresh > 0, by id: bt holds swept terms still valid near bcx */
    double refresh;           /* recompute swept terms after a move of refresh * dx */
    double nu_art_wall;       /* the wall's laminar equivalent of Monaghan's viscosity (m2/s) */
    double drag;              /* [fluid] wall_drag: the quadratic wall-drag coefficient C_f */
    double react_k;           /* the elastic reaction's k c0^2 / h ([numerics] wall_reaction) */
    long sweeps;              /* ray sweeps done (statistics) */
} wall_sa_state;

struct solver;
struct wall_method;
/* the method's row of wall_methods[] (wall.c) */
extern const struct wall_method wall_sa_method;

#endif
