/* The hot-loop part of SA-SPH (wall_sa.h): inline, specialised by the caller's constant pass
 * flags and dimension. Included by wall.h only. */
#ifndef SPATE_WALL_SA_INLINE_H
#define SPATE_WALL_SA_INLINE_H

#include "solver.h"

static inline int wall_sa_near(const solver *s, size_t i) { return s->sa.bt_of[i] != NULL; }

/* The quadratic wall drag of a particle with velocity vi and SA terms t: a wall shear stress
 * tau = rho C_f |u_t| u_t, u_t the velocity along the nearest face relative to the face's own,
 * spread over the particles as the SA surface integral spreads the wall: |gv| (the norm of the
 * boundary's kernel-gradient integral) is the integral of W over the wall surface near a plane,
 * and the fluid particles' kernel sum at the wall is 1/2, so a_i = -2 C_f |u_t| u_t |gv| gives
 * sum_i m_i a_i = -tau A over a wall of area A (tests/physics/wall_drag_2d.sh checks it). */
static inline void wall_sa_drag(const solver *s, const sab_terms *t, const double vi[3],
                                const int dim, double acc[3]) {
    const double *uw = s->sa.sab.fvel + 3 * t->fmin, *n = t->nmin;
    double u[3], un = 0, ut2 = 0, g2 = 0;
    for (int a = 0; a < 3; a++) {
        u[a] = vi[a] - uw[a];
        un += u[a] * n[a];
    }
    for (int a = 0; a < dim; a++) {
        u[a] -= un * n[a];
        ut2 += u[a] * u[a];
        g2 += t->gv[a] * t->gv[a];
    }
    double f = 2 * s->sa.drag * sqrt(ut2 * g2);
    for (int a = 0; a < dim; a++) acc[a] -= f * u[a];
}

/* SPHERA's elastic boundary reaction (Di Monaco et al. 2011, EACFM 5, 1-15; SPHERA's
 * AddElasticBoundaryReaction): where few particles are near a face and gravity presses them on
 * it (a thin sheet running over a terrain), the SA pressure term alone does not hold them off
 * the face, and they slide along it at a distance of a fraction of a millimetre, crossing at every
 * concave bend. A particle closer than z_min = dx/4 to its nearest face and approaching it gets
 * the acceleration a = -k c0^2 ln((h + z - z_min) / h) / h away from the face, the compressible
 * fluid's reaction (k = [numerics] wall_reaction, SPHERA's 1): zero at z_min, c0^2 z_min / h^2 at
 * the face. z is the distance from the particle's present place to the face's closest point and
 * the push is along the line between them: the face's normal above the face, the direction from
 * its edge past an edge (SPHERA's face and convex-edge terms in one; the plane's distance there
 * would read a particle beyond a ridge as touching the face's plane). SPHERA sums the faces the
 * particle projects into; here only the nearest face pushes, so that the two faces at a bend of
 * a terrain do not push twice. On the face's other side (a thin wall seen from behind, or terms
 * from before the particle went round an edge) it pushes away from the face on that side.
 * A terrain study has it off by default (case.c, numerics_by_scene): with it Malpasset went
 * unstable (docs/architecture.md, "Choices that differ from SPHERA"). */
#define WALL_SA_REACT_REACH 0.25 /* z_min / dx (SPHERA's zmincoeff) */
static inline void wall_sa_reaction(const solver *s, size_t i, const sab_terms *t,
                                    const double vi[3], const int dim, double acc[3]) {
    const sab_ctx *sab = &s->sa.sab;
    const double *v0 = sab->fv + 12 * t->fmin, *uw = sab->fvel + 3 * t->fmin, *n = t->nmin;
    const double zmin = WALL_SA_REACT_REACH * s->par.dx, h = s->par.h;
    double x[3] = {s->ps.x[0][i], s->ps.x[1][i], dim == 3 ? s->ps.x[2][i] : 0}, sd = 0;
    for (int a = 0; a < dim; a++) sd += (x[a] - v0[a]) * n[a];
    if (fabs(sd) >= zmin) return; /* the plane, and so the face, are farther than z_min */
    double cp[3], r[3] = {0, 0, 0}, z = 0, e[3] = {n[0], n[1], n[2]};
    sab_face_closest(sab, (size_t)t->fmin, x, cp);
    for (int a = 0; a < dim; a++) {
        r[a] = x[a] - cp[a];
        z += r[a] * r[a];
    }
    z = sqrt(z);
    if (z >= zmin) return;
    if (z - fabs(sd) > 1e-9 * h) { /* past an edge: from the edge's closest point */
        for (int a = 0; a < 3; a++) e[a] = r[a] / z;
    } else if (sd < 0) { /* behind the face's plane: away from it on that side */
        for (int a = 0; a < 3; a++) e[a] = -n[a];
    }
    double un = 0;
    for (int a = 0; a < dim; a++) un += (vi[a] - uw[a]) * e[a];
    if (un >= 0) return;
    double r_n = -s->sa.react_k * log((h + z - zmin) / h);
    for (int a = 0; a < dim; a++) acc[a] += r_n * e[a];
}

/* Particle i's SA terms (eq. 2.7's boundary integrals, eq. 2.6's, the smoothing's Gamma and
 * hydrostatic wall pressure) on top of its pair sums. The wall viscosity mirrors the ghost
 * velocity (no slip) or its normal part (free slip); Monaghan's viscosity enters as its
 * equivalent laminar viscosity, for a particle approaching the wall. The viscous terms follow the
 * pass's physics bits (PH_NU, PH_ALPHA: physics.h), so a pass built without them carries none of
 * their wall arithmetic; a pass built with every term (PH_ALL) tests the coefficients. */
static inline __attribute__((always_inline)) void
wall_sa_particle_add(const solver *s, size_t i, const int flags, const int dim, double acc[3],
                     double *dr, double *gm, double *spp) {
    const sab_terms *t = s->sa.bt_of[i];
    if (!t) return;
    const part_set *ps = &s->ps;
    const double vi[3] = {ps->v[0][i], ps->v[1][i], dim == 3 ? ps->v[2][i] : 0};
    const double rhoi = ps->rho[i], pi = ps->p[i], nu = s->par.nu;
    if (flags & SOL_MOMENTUM) {
        double pr2 = 2 * pi / rhoi;
        double mg3[3];
        sab_sym_mul(t->mg, s->par.g, mg3);
        for (int a = 0; a < dim; a++) acc[a] += pr2 * t->gv[a] + mg3[a];
        if ((flags & PH_NU) && nu > 0) {
            double lf[3];
            sab_sym_mul(t->lfn, vi, lf);
            for (int a = 0; a < dim; a++)
                acc[a] += 4 * nu * (t->lno * vi[a] - t->lnow[a] + lf[a] - t->lfnw[a]);
        }
        if (s->sa.drag > 0) wall_sa_drag(s, t, vi, dim, acc);
        if (s->sa.react_k > 0) wall_sa_reaction(s, i, t, vi, dim, acc);
        if ((flags & PH_ALPHA) && s->par.alpha > 0) {
            const double *uw = s->sa.sab.fvel + 3 * t->fmin;
            double un = (vi[0] - uw[0]) * t->nmin[0] + (vi[1] - uw[1]) * t->nmin[1] +
                        (vi[2] - uw[2]) * t->nmin[2];
            if (un < 0) {
                double la[3];
                sab_sym_mul(t->lan, vi, la);
                for (int a = 0; a < dim; a++)
                    acc[a] += 4 * s->sa.nu_art_wall * (la[a] - t->lanw[a]);
            }
        }
    }
    if (flags & SOL_CONTINUITY)
        *dr += 2 * rhoi * (t->qw - (vi[0] * t->q[0] + vi[1] * t->q[1] + vi[2] * t->q[2]));
    if (flags & SOL_SMOOTHING) {
        *gm += t->gamma;
        *spp += rhoi * (s->par.g[0] * t->pm[0] + s->par.g[1] * t->pm[1] + s->par.g[2] * t->pm[2]);
    }
}

/* Mirrors b (and particle i's velocity relative to the wall) back across face f's plane when
 * the segment a -> b crosses f from its fluid side to its back. A crossing from the back (a
 * particle returning from behind a face) is let through: mirroring it would keep the particle
 * behind. Returns 1 when b was mirrored. */
static inline int wall_sa_mirror(solver *s, size_t i, int32_t f, const double a[3], double b[3]) {
    const sab_ctx *sab = &s->sa.sab;
    double frac;
    if (!sab_segment_crosses(sab, f, a, b, &frac)) return 0;
    const double *nf = sab->fn + 3 * f, *v0 = sab->fv + 12 * f;
    const double *uw = sab->fvel + 3 * f;
    double sd = 0, vn = 0;
    for (int d = 0; d < s->par.dim; d++) {
        sd += (b[d] - v0[d]) * nf[d];
        vn += (s->ps.v[d][i] - uw[d]) * nf[d];
    }
    if (sd >= 0) return 0; /* came out on the fluid side */
    for (int d = 0; d < s->par.dim; d++) {
        b[d] -= 2 * sd * nf[d];
        if (vn < 0) s->ps.v[d][i] -= 2 * vn * nf[d];
    }
    return 1;
}

/* Particle i moves from a to b (dim components; b and its velocity are changed in place; a is
 * particle i's position in the arrays xfrom, whose cell's faces are tested): a move that
 * crossed a face from its fluid side is mirrored back across it, and the velocity's normal part
 * relative to the wall reversed; SA walls have no particles to stop a fast particle. A mirror
 * can put b behind another face (two faces of a valley meeting at a concave angle), so the
 * faces are tested again until no move crosses one; a move still crossing after
 * WALL_SA_MIRRORS passes leaves the particle at a. When the terms were computed this step at a
 * (terms_here, and no reuse: boundary_refresh = 0), a move shorter than their dmin, the
 * distance to the nearest face, cannot cross one, and no face is tested. Returns the number of
 * reflections. */
enum { WALL_SA_MIRRORS = 4 };
static inline __attribute__((always_inline)) long wall_sa_move(solver *s, size_t i,
                                                               const double *const *xfrom,
                                                               const double a[3], double b[3],
                                                               int terms_here) {
    const sab_terms *t = s->sa.bt_of[i];
    const cells_grid *g = &s->grid;
    if (!t) return 0;
    if (terms_here && s->sa.refresh <= 0) {
        double l2 = 0;
        for (int d = 0; d < s->par.dim; d++) l2 += (b[d] - a[d]) * (b[d] - a[d]);
        if (l2 < t->dmin * t->dmin) return 0;
    }
    long refl = 0;
    size_t cell = cells_cell_of(g, s->par.dim, (double *const *)xfrom, i);
    for (int pass = 0; pass <= WALL_SA_MIRRORS; pass++) {
        int crossed = 0;
        for (size_t q = g->fstart[cell]; q < g->fstart[cell + 1]; q++)
            crossed += wall_sa_mirror(s, i, g->fidx[q], a, b);
        refl += crossed;
        if (!crossed) return refl;
    }
    for (int d = 0; d < s->par.dim; d++) b[d] = a[d]; /* unresolved: stay */
    return refl;
}

#endif
