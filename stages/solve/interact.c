/* The pair loop: for every particle, a gather over the particles of the 3^d neighbouring cells
 * (periodic axes wrap with a coordinate shift) and then the SA boundary terms.
 *
 * One source, specialised at compile time: interact_one() is always inlined into one function
 * per (pass flags, dimension, kernel), so a pass that needs no continuity, or a 2D run, carries
 * no dead branches. Gather (each pair visited from both sides) keeps every particle's sums in a
 * fixed order, so results do not depend on the thread count.
 *
 * Terms (r_ij = x_i - x_j, grad_i W_ij = W'/r r_ij, V_j = m_j/rho_j):
 *   momentum (eq. 2.7):   a_i = g + f - sum m_j (p_i/rho_i^2 + p_j/rho_j^2) grad_i W_ij
 *                              - sum m_j Pi_ij grad_i W_ij            (Monaghan, approaching pairs)
 *                              + sum m_j nu (1/rho_i + 1/rho_j) r.gradW/(r^2 + eta^2) v_ij (Morris)
 *                              + 2 p_i/rho_i gv + mg.g + wall viscosity     (SA boundary, sabound.h)
 *   continuity (eq. 2.6): drho_i = sum m_j v_ij . grad_i W_ij + 2 rho_i (qw - v_i . q)
 *                              + delta-SPH: 2 delta h c0 sum V_j rhoT_ji (-W'/r) (Fourtakas 2019,
 *                                rhoT the density minus its hydrostatic part)
 *   smoothing sums:       gam_i = sum V_j W_ij + gamma, sp_i = sum V_j W_ij (p_j - p_i) + rho_i g.pm,
 *                         su_i = sum V_j W_ij (v_j - v_i)  (partial smoothing, Di Monaco 2011) */
#include <math.h>
#include <string.h>

#include "solver.h"

static inline __attribute__((always_inline)) void interact_one(solver *s, size_t i,
                                                               const int flags, const int dim,
                                                               const int kt, double *npairs) {
    const part_set *ps = &s->ps;
    const sol_grid *g = &s->grid;
    const kern *k = &s->k;
    const double R2 = s->R * s->R, h = s->h, eta2 = 0.01 * h * h;
    const double xi[3] = {ps->x[0][i], ps->x[1][i], dim == 3 ? ps->x[2][i] : 0};
    const double vi[3] = {ps->v[0][i], ps->v[1][i], dim == 3 ? ps->v[2][i] : 0};
    const double rhoi = ps->rho[i], pi = ps->p[i], pri = pi / (rhoi * rhoi);
    const double alpha_c = s->alpha * s->c0 * h, nu = s->nu;
    const double delta_c = 2 * s->cs.delta * h * s->c0, hyd = s->rho0 / (s->c0 * s->c0);
    double acc[3] = {0, 0, 0}, dr = 0, gm = 0, spp = 0, su[3] = {0, 0, 0};
    long np = 0;
    int ci[3] = {0, 0, 0};
    for (int a = 0; a < dim; a++) {
        int c = (int)floor((xi[a] - g->lo[a]) / g->cs[a]);
        ci[a] = c < 0 ? 0 : c >= g->n[a] ? g->n[a] - 1 : c;
    }
    const int zr = dim == 3 ? 1 : 0;
    for (int dz = -zr; dz <= zr; dz++)
        for (int dyc = -1; dyc <= 1; dyc++)
            for (int dxc = -1; dxc <= 1; dxc++) {
                int cc[3] = {ci[0] + dxc, ci[1] + dyc, ci[2] + dz};
                double shift[3] = {0, 0, 0};
                int skip = 0;
                for (int a = 0; a < dim; a++) {
                    if (cc[a] < 0 || cc[a] >= g->n[a]) {
                        if (!g->periodic[a]) {
                            skip = 1;
                            break;
                        }
                        double L = g->hi[a] - g->lo[a];
                        /* neighbour across the periodic edge: its coordinates shift by L */
                        if (cc[a] < 0) {
                            cc[a] += g->n[a];
                            shift[a] = -L;
                        } else {
                            cc[a] -= g->n[a];
                            shift[a] = L;
                        }
                    }
                }
                if (skip) continue;
                size_t c = ((size_t)cc[2] * g->n[1] + cc[1]) * g->n[0] + cc[0];
                for (size_t j = g->start[c]; j < g->start[c + 1]; j++) {
                    double rx = xi[0] - (ps->x[0][j] + shift[0]);
                    double ry = xi[1] - (ps->x[1][j] + shift[1]);
                    double rz = dim == 3 ? xi[2] - (ps->x[2][j] + shift[2]) : 0;
                    double r2 = rx * rx + ry * ry + rz * rz;
                    if (r2 >= R2) continue;
                    double r = sqrt(r2), mj = ps->mass[j], rhoj = ps->rho[j];
                    double vx = vi[0] - ps->v[0][j], vy = vi[1] - ps->v[1][j];
                    double vz = dim == 3 ? vi[2] - ps->v[2][j] : 0;
                    double vr = vx * rx + vy * ry + vz * rz;
                    double dwr = kern_dwr_t(k, kt, r);
                    if (flags & SOL_MOMENTUM) {
                        double f = -mj * (pri + ps->p[j] / (rhoj * rhoj));
                        if (alpha_c > 0 && vr < 0) {
                            double mu = vr / (r2 + eta2);
                            f += mj * alpha_c * mu * 2 / (rhoi + rhoj);
                        }
                        f *= dwr;
                        acc[0] += f * rx;
                        acc[1] += f * ry;
                        if (dim == 3) acc[2] += f * rz;
                        if (nu > 0) {
                            double fv = mj * nu * (1 / rhoi + 1 / rhoj) * dwr * r2 / (r2 + eta2);
                            acc[0] += fv * vx;
                            acc[1] += fv * vy;
                            if (dim == 3) acc[2] += fv * vz;
                        }
                        np++;
                    }
                    if (flags & SOL_CONTINUITY) {
                        dr += mj * dwr * vr;
                        if (delta_c > 0) {
                            double gr = s->g[0] * rx + s->g[1] * ry + (dim == 3 ? s->g[2] * rz : 0);
                            double rhot = (rhoj - rhoi) + hyd * gr;
                            dr -= delta_c * (mj / rhoj) * rhot * dwr;
                        }
                    }
                    if (flags & SOL_SMOOTHING) {
                        double w = kern_w_t(k, kt, r) * mj / rhoj;
                        gm += w;
                        spp += w * (ps->p[j] - pi);
                        su[0] -= w * vx;
                        su[1] -= w * vy;
                        if (dim == 3) su[2] -= w * vz;
                    }
                }
            }
    if (s->bi[i] >= 0) {
        const sab_terms *t = &s->bt[s->bi[i]];
        if (flags & SOL_MOMENTUM) {
            double pr2 = 2 * pi / rhoi;
            double mg3[3] = {t->mg[0] * s->g[0] + t->mg[3] * s->g[1] + t->mg[4] * s->g[2],
                             t->mg[3] * s->g[0] + t->mg[1] * s->g[1] + t->mg[5] * s->g[2],
                             t->mg[4] * s->g[0] + t->mg[5] * s->g[1] + t->mg[2] * s->g[2]};
            for (int a = 0; a < dim; a++) acc[a] += pr2 * t->gv[a] + mg3[a];
            /* wall viscosity: ghost velocity mirrored (no slip) or its normal part (free slip);
             * artificial viscosity as its equivalent laminar viscosity, for approaching walls */
            double lv[3] = {0, 0, 0};
            if (nu > 0) {
                double lf[3] = {t->lfn[0] * vi[0] + t->lfn[3] * vi[1] + t->lfn[4] * vi[2],
                                t->lfn[3] * vi[0] + t->lfn[1] * vi[1] + t->lfn[5] * vi[2],
                                t->lfn[4] * vi[0] + t->lfn[5] * vi[1] + t->lfn[2] * vi[2]};
                for (int a = 0; a < dim; a++)
                    lv[a] += 4 * nu * (t->lno * vi[a] - t->lnow[a] + lf[a] - t->lfnw[a]);
            }
            if (alpha_c > 0) {
                const double *uw = s->sab.fvel + 3 * t->fmin;
                double un = (vi[0] - uw[0]) * t->nmin[0] + (vi[1] - uw[1]) * t->nmin[1] +
                            (vi[2] - uw[2]) * t->nmin[2];
                if (un < 0) {
                    double la[3] = {t->lan[0] * vi[0] + t->lan[3] * vi[1] + t->lan[4] * vi[2],
                                    t->lan[3] * vi[0] + t->lan[1] * vi[1] + t->lan[5] * vi[2],
                                    t->lan[4] * vi[0] + t->lan[5] * vi[1] + t->lan[2] * vi[2]};
                    for (int a = 0; a < dim; a++)
                        lv[a] += 4 * s->nu_art_wall * (la[a] - t->lanw[a]);
                }
            }
            for (int a = 0; a < dim; a++) acc[a] += lv[a];
        }
        if (flags & SOL_CONTINUITY)
            dr += 2 * rhoi * (t->qw - (vi[0] * t->q[0] + vi[1] * t->q[1] + vi[2] * t->q[2]));
        if (flags & SOL_SMOOTHING) {
            gm += t->gamma;
            spp += rhoi * (s->g[0] * t->pm[0] + s->g[1] * t->pm[1] + s->g[2] * t->pm[2]);
        }
    }
    if (flags & SOL_MOMENTUM) {
        for (int a = 0; a < dim; a++) s->a[a][i] = acc[a] + s->g[a] + s->fb[a];
        *npairs += (double)np - 1; /* the particle itself is not a pair */
    }
    if (flags & SOL_CONTINUITY) s->drho[i] = dr;
    if (flags & SOL_SMOOTHING) {
        s->gam[i] = gm;
        s->sp[i] = spp;
        for (int a = 0; a < dim; a++) s->su[a][i] = su[a];
    }
}

#define INTERACT_PASS(NAME, FLAGS, DIM, KT)                                        \
    static double NAME(solver *s) {                                                \
        double np = 0;                                                             \
        size_t n = s->ps.n;                                                        \
        _Pragma("omp parallel for schedule(static) reduction(+ : np)")             \
        for (size_t i = 0; i < n; i++) interact_one(s, i, FLAGS, DIM, KT, &np);    \
        return np;                                                                 \
    }

/* the passes the integrators use, for 2D/3D and both kernels */
#define INTERACT_DIM_KERNEL(DIM, KT, SUF)                                                      \
    INTERACT_PASS(pass_m_##SUF, SOL_MOMENTUM, DIM, KT)                                         \
    INTERACT_PASS(pass_cs_##SUF, SOL_CONTINUITY | SOL_SMOOTHING, DIM, KT)                      \
    INTERACT_PASS(pass_mc_##SUF, SOL_MOMENTUM | SOL_CONTINUITY, DIM, KT)                       \
    INTERACT_PASS(pass_mcs_##SUF, SOL_MOMENTUM | SOL_CONTINUITY | SOL_SMOOTHING, DIM, KT)     \
    static double pass_##SUF(solver *s, int flags) {                                           \
        switch (flags) {                                                                       \
        case SOL_MOMENTUM: return pass_m_##SUF(s);                                             \
        case SOL_CONTINUITY | SOL_SMOOTHING: return pass_cs_##SUF(s);                          \
        case SOL_MOMENTUM | SOL_CONTINUITY: return pass_mc_##SUF(s);                           \
        default: return pass_mcs_##SUF(s);                                                     \
        }                                                                                      \
    }

INTERACT_DIM_KERNEL(2, KERN_CUBIC, 2c)
INTERACT_DIM_KERNEL(3, KERN_CUBIC, 3c)
INTERACT_DIM_KERNEL(2, KERN_WENDLAND, 2w)
INTERACT_DIM_KERNEL(3, KERN_WENDLAND, 3w)

double interact(solver *s, int flags) {
    int wend = s->k.type == KERN_WENDLAND;
    if (s->dim == 2) return wend ? pass_2w(s, flags) : pass_2c(s, flags);
    return wend ? pass_3w(s, flags) : pass_3c(s, flags);
}
