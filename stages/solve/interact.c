/* The pair loop: for every particle, a gather over its neighbours within R = 2h, then the SA
 * boundary terms.
 *
 * A pass that finds neighbours (SOL_FIND) walks the 3^d cells around the particle (periodic
 * axes wrap with a coordinate shift) and records each neighbour's index and the stencil cell it
 * came from (which fixes the periodic shift) in the list of its chunk of particles; a later
 * pass at the same positions (leapfrog's continuity pass) reads the list instead of walking
 * cells again. The
 * per-particle work runs over the neighbours in a branch-free loop (`omp simd`), so the
 * compiler vectorises the kernel and the terms.
 *
 * One source, specialised at compile time: interact_one() is always inlined into one function
 * per (pass flags, dimension, kernel), so a 2D pass without continuity carries no dead code.
 * Gather (each pair seen from both sides) sums every particle's terms in a fixed order, so
 * results do not depend on the thread count.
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
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "log.h"
#include "solver.h"

/* per-thread scratch: the current particle's neighbours and their offsets */
typedef struct {
    size_t cap;
    int32_t *j;
    double *rx, *ry, *rz;
} nb_scratch;

static int nb_scratch_grow_slow(nb_scratch *sc, size_t need) {
    size_t cap = need + need / 2 + 64;
    int32_t *j = realloc(sc->j, cap * sizeof(int32_t));
    if (j) sc->j = j;
    double *a = realloc(sc->rx, cap * sizeof(double));
    if (a) sc->rx = a;
    double *b = realloc(sc->ry, cap * sizeof(double));
    if (b) sc->ry = b;
    double *c = realloc(sc->rz, cap * sizeof(double));
    if (c) sc->rz = c;
    if (!j || !a || !b || !c) return -1;
    sc->cap = cap;
    return 0;
}

static inline int nb_scratch_grow(nb_scratch *sc, size_t need) {
    return need <= sc->cap ? 0 : nb_scratch_grow_slow(sc, need);
}

static int nb_list_grow_slow(sol_nblist *l, size_t need) {
    size_t cap = need + need / 2 + 1024;
    int32_t *j = realloc(l->j, cap * sizeof(int32_t));
    if (j) l->j = j;
    uint8_t *c = realloc(l->code, cap);
    if (c) l->code = c;
    if (!j || !c) return -1;
    l->cap = cap;
    return 0;
}

static inline int nb_list_grow(sol_nblist *l, size_t need) {
    return need <= l->cap ? 0 : nb_list_grow_slow(l, need);
}

/* The cell of x along each axis and the periodic shift of each of the 3^d stencil cells
 * (code = (dz+1) 9 + (dy+1) 3 + (dx+1)); returns 0 for cells outside a non-periodic grid. */
static inline __attribute__((always_inline)) void stencil(const sol_grid *g, int dim, const double *xi, int ci[3],
                           double shift[27][3], uint8_t valid[27], size_t cell[27]) {
    for (int a = 0; a < 3; a++) {
        if (a >= dim) {
            ci[a] = 0;
            continue;
        }
        ci[a] = grid_axis_index(g, a, xi[a]);
    }
    int c0 = dim == 3 ? 0 : 9, c1 = dim == 3 ? 27 : 18; /* 2D: the dz = 0 layer only */
    for (int code = 0; code < 27; code++) valid[code] = 0;
    for (int code = c0; code < c1; code++) {
        int d[3] = {code % 3 - 1, (code / 3) % 3 - 1, code / 9 - 1}, cc[3];
        valid[code] = 1;
        for (int a = 0; a < 3; a++) {
            shift[code][a] = 0;
            cc[a] = ci[a] + d[a];
            if (a >= dim) {
                if (d[a]) valid[code] = 0;
                cc[a] = 0;
                continue;
            }
            if (cc[a] < 0 || cc[a] >= g->n[a]) {
                if (!g->periodic[a]) {
                    valid[code] = 0;
                    continue;
                }
                double L = g->hi[a] - g->lo[a];
                shift[code][a] = cc[a] < 0 ? -L : L;
                cc[a] += cc[a] < 0 ? g->n[a] : -g->n[a];
            }
        }
        cell[code] = valid[code] ? ((size_t)cc[2] * g->n[1] + cc[1]) * g->n[0] + cc[0] : 0;
    }
}

/* Walks the stencil cells of particle i, appends its neighbours (j != i, r < R) to the
 * list of its chunk and fills the scratch offsets. Returns the neighbour count or -1. */
static inline __attribute__((always_inline)) long nb_find(solver *s, size_t i, const int dim,
                                                          sol_nblist *l, nb_scratch *sc) {
    const part_set *ps = &s->ps;
    const sol_grid *g = &s->grid;
    const double R2 = s->R * s->R;
    const double xi[3] = {ps->x[0][i], ps->x[1][i], dim == 3 ? ps->x[2][i] : 0};
    int ci[3];
    double shift[27][3];
    uint8_t valid[27];
    size_t cell[27];
    stencil(g, dim, xi, ci, shift, valid, cell);
    long nk = 0;
    s->nb_start[i] = l->n;
    /* Candidate ranges: the three cells of a stencil row along x are contiguous in the sorted
     * order, so a row is one range unless it wraps a periodic x edge or leaves the grid. */
    size_t r0[27], r1[27];
    int rcode[27], nr = 0;
    size_t ncand = 0;
    for (int row = dim == 3 ? 0 : 3; row < (dim == 3 ? 9 : 6); row++) {
        int cl = 3 * row, cm = cl + 1, cr = cl + 2; /* codes of dx = -1, 0, +1 */
        if (!valid[cm]) continue;
        int plain = valid[cl] && valid[cr] && shift[cl][0] == 0 && shift[cr][0] == 0;
        if (plain) {
            r0[nr] = g->start[cell[cl]];
            r1[nr] = g->start[cell[cr] + 1];
            rcode[nr++] = cm;
        } else {
            for (int code = cl; code <= cr; code++) {
                if (!valid[code]) continue;
                r0[nr] = g->start[cell[code]];
                r1[nr] = g->start[cell[code] + 1];
                rcode[nr++] = code;
            }
        }
    }
    for (int q = 0; q < nr; q++) ncand += r1[q] - r0[q];
    if (nb_list_grow(l, l->n + ncand + 1) || nb_scratch_grow(sc, ncand + 1)) return -1;
    /* local restrict pointers: the byte stores of the codes must not make the compiler reload
     * the list and scratch headers (a char store may alias anything) */
    int32_t *restrict sj = sc->j;
    double *restrict srx = sc->rx, *restrict sry = sc->ry, *restrict srz = sc->rz;
    uint8_t *restrict lc = l->code + l->n;
    const double *restrict X = ps->x[0], *restrict Y = ps->x[1];
    const double *restrict Z = dim == 3 ? ps->x[2] : ps->x[0];
    for (int q = 0; q < nr; q++) {
        int code = rcode[q];
        double sx = xi[0] - shift[code][0], sy = xi[1] - shift[code][1], sz = xi[2] - shift[code][2];
        /* branch-free compaction: every candidate is written, the count advances for those
         * inside the support */
        for (size_t j = r0[q]; j < r1[q]; j++) {
            double rx = sx - X[j], ry = sy - Y[j];
            double rz = dim == 3 ? sz - Z[j] : 0;
            double r2 = rx * rx + ry * ry + rz * rz;
            sj[nk] = (int32_t)j;
            srx[nk] = rx;
            sry[nk] = ry;
            if (dim == 3) srz[nk] = rz;
            lc[nk] = (uint8_t)code;
            nk += (r2 < R2) & (j != i);
        }
    }
    memcpy(l->j + l->n, sc->j, (size_t)nk * sizeof(int32_t));
    l->n += (size_t)nk;
    s->nb_count[i] = (int32_t)nk;
    return nk;
}

/* Reads particle i's neighbours back from the list (positions unchanged since nb_find). */
static inline __attribute__((always_inline)) long nb_load(solver *s, size_t i, const int dim,
                                                          const sol_nblist *l, nb_scratch *sc) {
    const part_set *ps = &s->ps;
    const double xi[3] = {ps->x[0][i], ps->x[1][i], dim == 3 ? ps->x[2][i] : 0};
    long nk = s->nb_count[i];
    if (nb_scratch_grow(sc, (size_t)nk)) return -1;
    const int32_t *lj = l->j + s->nb_start[i];
    if (!s->grid.any_periodic) { /* no shifts: offsets straight from the positions */
        for (long k = 0; k < nk; k++) {
            int32_t j = lj[k];
            sc->j[k] = j;
            sc->rx[k] = xi[0] - ps->x[0][j];
            sc->ry[k] = xi[1] - ps->x[1][j];
            if (dim == 3) sc->rz[k] = xi[2] - ps->x[2][j];
        }
        return nk;
    }
    int ci[3];
    double shift[27][3];
    uint8_t valid[27];
    size_t cell[27];
    stencil(&s->grid, dim, xi, ci, shift, valid, cell);
    const uint8_t *lc = l->code + s->nb_start[i];
    for (long k = 0; k < nk; k++) {
        int32_t j = lj[k];
        const double *sh = shift[lc[k]];
        sc->j[k] = j;
        sc->rx[k] = xi[0] - sh[0] - ps->x[0][j];
        sc->ry[k] = xi[1] - sh[1] - ps->x[1][j];
        if (dim == 3) sc->rz[k] = xi[2] - sh[2] - ps->x[2][j];
    }
    return nk;
}

/* W(q) / sigma without branches (0 < q): cubic B-spline as 1/4 (2-q)^3_+ - (1-q)^3_+ */
static inline __attribute__((always_inline)) double kern_wq(const int kt, double q) {
    if (kt == KERN_CUBIC) {
        double a = 2 - q, b = 1 - q;
        a = a > 0 ? a : 0;
        b = b > 0 ? b : 0;
        return 0.25 * a * a * a - b * b * b;
    }
    double a = 1 - 0.5 * q;
    a = a > 0 ? a : 0;
    double a2 = a * a;
    return a2 * a2 * (2 * q + 1);
}

/* (W'/r) h^2 / sigma without branches (0 < q) */
static inline __attribute__((always_inline)) double kern_dwrq(const int kt, double q) {
    if (kt == KERN_CUBIC) {
        double a = 2 - q;
        a = a > 0 ? a : 0;
        double inner = -3 + 2.25 * q, outer = -0.75 * a * a / (q > 1e-9 ? q : 1e-9);
        return q < 1 ? inner : outer;
    }
    double a = 1 - 0.5 * q;
    a = a > 0 ? a : 0;
    return -5 * a * a * a;
}

static inline __attribute__((always_inline)) void interact_one(solver *s, size_t i,
                                                               const int flags, const int dim,
                                                               const int kt, nb_scratch *sc,
                                                               long nk) {
    const part_set *ps = &s->ps;
    const kern *k = &s->k;
    const double h = s->h, eta2 = 0.01 * h * h;
    const double vi0 = ps->v[0][i], vi1 = ps->v[1][i], vi2 = dim == 3 ? ps->v[2][i] : 0;
    const double vi[3] = {vi0, vi1, vi2};
    const double rhoi = ps->rho[i], pi = ps->p[i], pri = pi / (rhoi * rhoi);
    const double alpha_c = s->alpha * s->c0 * h, nu = s->nu;
    const double delta_c = 2 * s->cs.delta * h * s->c0, hyd = s->rho0 / (s->c0 * s->c0);
    const double g0 = s->g[0], g1 = s->g[1], g2 = s->g[2];
    const double *V0 = ps->v[0], *V1 = ps->v[1], *V2 = dim == 3 ? ps->v[2] : ps->v[0];
    const double *P = ps->p, *RHO = ps->rho, *M = ps->mass;
    const double *PR = s->pr, *IRHO = s->irho, *VOL = s->vol; /* p/rho^2, 1/rho, m/rho */
    const double iri = 1 / rhoi, sw = k->sigma, sdwr = k->sigma * k->inv_h * k->inv_h;
    const int32_t *J = sc->j;
    const double *RX = sc->rx, *RY = sc->ry, *RZ = sc->rz;
    double ax = 0, ay = 0, az = 0, dr = 0, gm = 0, spp = 0, sux = 0, suy = 0, suz = 0;
#pragma omp simd reduction(+ : ax, ay, az, dr, gm, spp, sux, suy, suz)
    for (long n = 0; n < nk; n++) {
        int32_t j = J[n];
        double rx = RX[n], ry = RY[n], rz = dim == 3 ? RZ[n] : 0;
        double r2 = rx * rx + ry * ry + rz * rz, q = sqrt(r2) * k->inv_h;
        double dwr = sdwr * kern_dwrq(kt, q);
        double mj = M[j], rhoj = RHO[j], pj = P[j];
        double vx = vi0 - V0[j], vy = vi1 - V1[j], vz = dim == 3 ? vi2 - V2[j] : 0;
        double vr = vx * rx + vy * ry + vz * rz;
        if (flags & SOL_MOMENTUM) {
            /* Monaghan: only approaching pairs (vr < 0), 1/rho_mean as the mean of 1/rho */
            double ir2 = 1 / (r2 + eta2), irho = iri + IRHO[j];
            double mu = (vr < 0 ? vr : 0) * ir2;
            double f = mj * dwr * (alpha_c * mu * irho - (pri + PR[j]));
            double fv = nu * mj * irho * dwr * r2 * ir2;
            ax += f * rx + fv * vx;
            ay += f * ry + fv * vy;
            if (dim == 3) az += f * rz + fv * vz;
        }
        if (flags & SOL_CONTINUITY) {
            double gr = g0 * rx + g1 * ry + (dim == 3 ? g2 * rz : 0);
            double rhot = (rhoj - rhoi) + hyd * gr;
            dr += mj * dwr * vr - delta_c * VOL[j] * rhot * dwr;
        }
        if (flags & SOL_SMOOTHING) {
            double wv = sw * kern_wq(kt, q) * VOL[j];
            gm += wv;
            spp += wv * (pj - pi);
            sux -= wv * vx;
            suy -= wv * vy;
            if (dim == 3) suz -= wv * vz;
        }
    }
    double acc[3] = {ax, ay, az}, su[3] = {sux, suy, suz};
    if (flags & SOL_SMOOTHING) gm += ps->mass[i] / rhoi * kern_w_t(k, kt, 0); /* the particle itself */
    if (s->bi[i] >= 0) {
        const sab_terms *t = &s->bt[s->bi[i]];
        if (flags & SOL_MOMENTUM) {
            double pr2 = 2 * pi / rhoi;
            double mg3[3];
            sab_sym_mul(t->mg, s->g, mg3);
            for (int a = 0; a < dim; a++) acc[a] += pr2 * t->gv[a] + mg3[a];
            /* wall viscosity: ghost velocity mirrored (no slip) or its normal part (free slip);
             * artificial viscosity as its equivalent laminar viscosity, for approaching walls */
            if (nu > 0) {
                double lf[3];
                sab_sym_mul(t->lfn, vi, lf);
                for (int a = 0; a < dim; a++)
                    acc[a] += 4 * nu * (t->lno * vi[a] - t->lnow[a] + lf[a] - t->lfnw[a]);
            }
            if (alpha_c > 0) {
                const double *uw = s->sab.fvel + 3 * t->fmin;
                double un = (vi[0] - uw[0]) * t->nmin[0] + (vi[1] - uw[1]) * t->nmin[1] +
                            (vi[2] - uw[2]) * t->nmin[2];
                if (un < 0) {
                    double la[3];
                    sab_sym_mul(t->lan, vi, la);
                    for (int a = 0; a < dim; a++)
                        acc[a] += 4 * s->nu_art_wall * (la[a] - t->lanw[a]);
                }
            }
        }
        if (flags & SOL_CONTINUITY)
            dr += 2 * rhoi * (t->qw - (vi[0] * t->q[0] + vi[1] * t->q[1] + vi[2] * t->q[2]));
        if (flags & SOL_SMOOTHING) {
            gm += t->gamma;
            spp += rhoi * (g0 * t->pm[0] + g1 * t->pm[1] + g2 * t->pm[2]);
        }
    }
    if (flags & SOL_MOMENTUM)
        for (int a = 0; a < dim; a++) s->a[a][i] = acc[a] + s->g[a] + s->fb[a];
    if (flags & SOL_CONTINUITY) s->drho[i] = dr;
    if (flags & SOL_SMOOTHING) {
        s->gam[i] = gm;
        s->sp[i] = spp;
        for (int a = 0; a < dim; a++) s->su[a][i] = su[a];
    }
}

/* Particles are taken in chunks of SOL_CHUNK, each with its own list buffer, so a pass that
 * reads the lists finds a chunk's lists wherever the thread that found them ran. The schedule
 * is static (each thread a contiguous block of chunks): a dynamic one moved particle data
 * between the cores' caches every pass and was measured no faster on 2 threads than on 1. */
#define INTERACT_PASS(NAME, FLAGS, DIM, KT)                                                  \
    static double NAME(solver *s) {                                                          \
        double np = 0;                                                                       \
        int err = 0;                                                                         \
        size_t n = s->ps.n, nchunk = (n + SOL_CHUNK - 1) / SOL_CHUNK;                        \
        _Pragma("omp parallel reduction(+ : np, err)") {                                     \
            nb_scratch sc = {0, 0, 0, 0, 0};                                                 \
            _Pragma("omp for schedule(static)")                                              \
            for (size_t ch = 0; ch < nchunk; ch++) {                                         \
                sol_nblist *l = &s->nbl[ch];                                                 \
                size_t i1 = (ch + 1) * SOL_CHUNK < n ? (ch + 1) * SOL_CHUNK : n;             \
                if ((FLAGS) & SOL_FIND) l->n = 0;                                            \
                for (size_t i = ch * SOL_CHUNK; i < i1 && !err; i++) {                       \
                    long nk = ((FLAGS) & SOL_FIND) ? nb_find(s, i, DIM, l, &sc)              \
                                                   : nb_load(s, i, DIM, l, &sc);             \
                    if (nk < 0) {                                                            \
                        err = 1;                                                             \
                        break;                                                               \
                    }                                                                        \
                    interact_one(s, i, (FLAGS), DIM, KT, &sc, nk);                           \
                    np += (double)nk;                                                        \
                }                                                                            \
            }                                                                                \
            free(sc.j);                                                                      \
            free(sc.rx);                                                                     \
            free(sc.ry);                                                                     \
            free(sc.rz);                                                                     \
        }                                                                                    \
        return err ? -1 : np;                                                                \
    }

/* the passes the integrators use, for 2D/3D and both kernels */
#define INTERACT_DIM_KERNEL(DIM, KT, SUF)                                                      \
    INTERACT_PASS(pass_fm_##SUF, SOL_FIND | SOL_MOMENTUM, DIM, KT)                             \
    INTERACT_PASS(pass_cs_##SUF, SOL_CONTINUITY | SOL_SMOOTHING, DIM, KT)                      \
    INTERACT_PASS(pass_c_##SUF, SOL_CONTINUITY, DIM, KT)                                       \
    INTERACT_PASS(pass_fmc_##SUF, SOL_FIND | SOL_MOMENTUM | SOL_CONTINUITY, DIM, KT)           \
    INTERACT_PASS(pass_fmcs_##SUF, SOL_FIND | SOL_MOMENTUM | SOL_CONTINUITY | SOL_SMOOTHING,   \
                  DIM, KT)                                                                     \
    static double pass_##SUF(solver *s, int flags) {                                           \
        switch (flags) {                                                                       \
        case SOL_FIND | SOL_MOMENTUM: return pass_fm_##SUF(s);                                 \
        case SOL_CONTINUITY | SOL_SMOOTHING: return pass_cs_##SUF(s);                          \
        case SOL_CONTINUITY: return pass_c_##SUF(s);                                           \
        case SOL_FIND | SOL_MOMENTUM | SOL_CONTINUITY: return pass_fmc_##SUF(s);               \
        case SOL_FIND | SOL_MOMENTUM | SOL_CONTINUITY | SOL_SMOOTHING: return pass_fmcs_##SUF(s); \
        default: return -1;                                                                    \
        }                                                                                      \
    }

INTERACT_DIM_KERNEL(2, KERN_CUBIC, 2c)
INTERACT_DIM_KERNEL(3, KERN_CUBIC, 3c)
INTERACT_DIM_KERNEL(2, KERN_WENDLAND, 2w)
INTERACT_DIM_KERNEL(3, KERN_WENDLAND, 3w)

int interact_alloc(solver *s) {
    s->nbl_chunks = (s->ps.n + SOL_CHUNK - 1) / SOL_CHUNK;
    /* cache-line aligned: the lists of two chunks never share a line */
    s->nbl = aligned_alloc(64, (s->nbl_chunks + 1) * sizeof(sol_nblist));
    if (s->nbl) memset(s->nbl, 0, (s->nbl_chunks + 1) * sizeof(sol_nblist));
    s->nb_start = calloc(s->ps.n + 1, sizeof(size_t));
    s->nb_count = calloc(s->ps.n + 1, sizeof(int32_t));
    s->pr = calloc(s->ps.n + 1, sizeof(double));
    s->irho = calloc(s->ps.n + 1, sizeof(double));
    s->vol = calloc(s->ps.n + 1, sizeof(double));
    if (!s->nbl || !s->nb_start || !s->nb_count || !s->pr || !s->irho || !s->vol) {
        log_error("out of memory for the neighbour lists of %zu particles", s->ps.n);
        return -1;
    }
    return 0;
}

void interact_free(solver *s) {
    for (size_t t = 0; t < s->nbl_chunks && s->nbl; t++) {
        free(s->nbl[t].j);
        free(s->nbl[t].code);
    }
    free(s->nbl);
    free(s->nb_start);
    free(s->nb_count);
    free(s->pr);
    free(s->irho);
    free(s->vol);
}

/* per-particle factors the pair terms use: p/rho^2, 1/rho, m/rho */
static void interact_prepare(solver *s) {
    size_t n = s->ps.n;
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < n; i++) {
        double ir = 1 / s->ps.rho[i];
        s->irho[i] = ir;
        s->pr[i] = s->ps.p[i] * ir * ir;
        s->vol[i] = s->ps.mass[i] * ir;
    }
}

double interact(solver *s, int flags) {
    /* a pass that reuses the lists runs at the state of the pass that found them (leapfrog's
     * continuity pass: only v changed since), so the factors are still current */
    if (flags & SOL_FIND) interact_prepare(s);
    int wend = s->k.type == KERN_WENDLAND;
    double np = s->dim == 2 ? (wend ? pass_2w(s, flags) : pass_2c(s, flags))
                            : (wend ? pass_3w(s, flags) : pass_3c(s, flags));
    if (np < 0) log_error("out of memory in the neighbour search (%zu particles)", s->ps.n);
    return np;
}
