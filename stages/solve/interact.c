/* The pair loop: for every particle, a gather over the particles within R = 2h, then the
 * boundary method's terms (wall.h).
 *
 * Neighbours are not listed. Particles are sorted by cell (cells.c), so the three cells of a
 * stencil row along x are one contiguous index range. For each cell, the candidates of its 3
 * (2D) or 9 (3D) row ranges are copied once into a per-thread buffer (pair_cands), padded to
 * whole vectors; every particle of the cell then runs one branch-free loop over all of them,
 * and the kernel's compact support zeroes those with r >= R. About a third of the candidates
 * are inside the support in 2D (a sixth in 3D); measured on this machine, this beat the earlier
 * neighbour lists with gathered double loads by ~1.7x in 2D with the same compiler flags
 * (docs/architecture.md, "Pair loop"). The particle itself is one of its candidates: it adds
 * exactly zero to the gradient terms (r = 0, v_ij = 0) and its own W(0) V_i to the Shepard sum.
 *
 * Precision: positions are taken relative to the cell centre in double and only then rounded to
 * float32, so offsets r_ij keep ~1e-7 of R however large the domain; the per-particle factors
 * are float32 copies (s->pd) made by interact() before its pass, with the density as rho - rho0
 * (so density differences keep their digits). Kernel, terms and the sums over one particle's
 * neighbours are float32 (16 lanes on AVX-512); the SA boundary terms and everything after the
 * sums are double.
 *
 * One source, specialised at compile time: pair_terms() is always inlined into one function
 * per (pass kind, physics variant, dimension, kernel), and each of those is compiled for
 * x86-64-v4, -v3 and the baseline (SPATE_HOT, common/simd.h), so a pass carries no dead code
 * for terms the scene does not use and the binary still runs on any x86-64. Sums are kept per
 * lane and reduced once per particle (lanes_sum). Gather (each pair seen from both sides) sums
 * every particle's terms in a fixed order, so results do not depend on the thread count.
 *
 * Terms (r_ij = x_i - x_j, grad_i W_ij = W'/r r_ij, V_j = m_j/rho_j):
 *   momentum (eq. 2.7):   a_i = g + f - sum m_j (p_i/rho_i^2 + p_j/rho_j^2) grad_i W_ij
 *                              - sum m_j Pi_ij grad_i W_ij            (Monaghan, approaching pairs:
 *                                Pi_ij = -alpha c0 h v_ij.r_ij / ((r^2 + eta^2) rho_mean))
 *                              + sum m_j nu (1/rho_i + 1/rho_j) r.gradW/(r^2 + eta^2) v_ij (Morris)
 *                              + the boundary method's terms (wall.h; SA-SPH: wall_sa_inline.h)
 *   continuity (eq. 2.6): drho_i = sum m_j v_ij . grad_i W_ij + the boundary method's terms
 *                              + delta-SPH: 2 delta h c0 sum V_j rhoT_ji (-W'/r) (Fourtakas 2019,
 *                                rhoT the density minus its hydrostatic part)
 *   smoothing sums:       gam_i = sum V_j W_ij (+ the boundary's), sp_i = sum V_j W_ij (p_j - p_i)
 *                         (+ the boundary's),
 *                         su_i = sum V_j W_ij (v_j - v_i)  (partial smoothing, Di Monaco 2011)
 *
 * Walls thinner than R: candidate j is hidden from particle i when the two lie strictly on
 * opposite sides of a face's plane and the segment between them crosses it inside the face
 * (visibility.h). A hidden candidate's mass and volume count as zero in all of i's sums; the SA
 * terms already treat what lies behind the face as solid. Only faces seen from both sides this
 * evaluation can hide a pair (the boundary method lists them: wall_sa.c), and only the cells
 * whose face lists hold one run the mask: there a pass built with PH_VIS computes each
 * particle's mask over the cell's candidates (vis_mask) and multiplies it into m_j and V_j. A
 * step with no such face runs the passes without PH_VIS, the code and results of a scene
 * without thin walls unchanged. */
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "bed.h"
#include "log.h"
#include "simd.h"
#include "wall.h"


/* One contiguous candidate range of a stencil and the periodic shift of its cells. */
typedef struct {
    size_t j0, j1;
    double sh[3];
} nb_range;

/* The candidate ranges of cell c: one per stencil row along x (3 rows in 2D, 9 in 3D), split
 * into single cells where the row wraps a periodic x edge. Rows outside a non-periodic grid are
 * left out. Also gives the cell's centre xc. Returns the number of ranges (at most 27). */
static int cell_ranges(const cells_grid *g, int dim, size_t c, nb_range r[27], double xc[3]) {
    int ci[3] = {(int)(c % (size_t)g->n[0]), (int)((c / (size_t)g->n[0]) % (size_t)g->n[1]),
                 (int)(c / ((size_t)g->n[0] * g->n[1]))};
    for (int a = 0; a < 3; a++) xc[a] = a < dim ? g->lo[a] + (ci[a] + 0.5) * g->cs[a] : 0;
    int nr = 0;
    int zlo = dim == 3 ? -1 : 0, zhi = dim == 3 ? 1 : 0;
    for (int dz = zlo; dz <= zhi; dz++)
        for (int dy = -1; dy <= 1; dy++) {
            int cc[3] = {0, ci[1] + dy, ci[2] + dz};
            double sh[3] = {0, 0, 0};
            int ok = 1;
            for (int a = 1; a < dim; a++) {
                if (cc[a] >= 0 && cc[a] < g->n[a]) continue;
                if (!g->periodic[a]) {
                    ok = 0;
                    break;
                }
                double L = g->hi[a] - g->lo[a];
                sh[a] = cc[a] < 0 ? -L : L;
                cc[a] += cc[a] < 0 ? g->n[a] : -g->n[a];
            }
            if (!ok) continue;
            size_t row = ((size_t)cc[2] * g->n[1] + cc[1]) * g->n[0];
            int x0 = ci[0] - 1, x1 = ci[0] + 1;
            if (!g->periodic[0] || (x0 >= 0 && x1 < g->n[0])) {
                x0 = x0 < 0 ? 0 : x0;
                x1 = x1 >= g->n[0] ? g->n[0] - 1 : x1;
                r[nr] = (nb_range){g->start[row + x0], g->start[row + x1 + 1], {0, sh[1], sh[2]}};
                nr++;
                continue;
            }
            double L = g->hi[0] - g->lo[0];
            for (int x = x0; x <= x1; x++) {
                int xw = x < 0 ? x + g->n[0] : x >= g->n[0] ? x - g->n[0] : x;
                double sx = x < 0 ? -L : x >= g->n[0] ? L : 0;
                r[nr] = (nb_range){g->start[row + xw], g->start[row + xw + 1], {sx, sh[1], sh[2]}};
                nr++;
            }
        }
    return nr;
}

/* Candidates are processed in whole vectors of PAIR_VEC lanes (AVX-512 float32). */
#define PAIR_VEC 16

/* The physics variants of a pass are the PH_ bits (physics.h) above its pass kind
 * (SOL_MOMENTUM ...): Morris's laminar viscosity (PH_NU), Monaghan's artificial viscosity
 * (PH_ALPHA) and the delta-SPH density diffusion (PH_DELTA), each the bit of its row in the
 * physics table, set in s->par.ph when the row is on; PH_VIS is the visibility mask. A pass built
 * without one leaves out its arithmetic: the default inviscid scene pays nothing for viscosity (a
 * quarter of the momentum pass's arithmetic). Leaving a term out gives what the full pass gives
 * with its coefficient at 0, up to float32 rounding (the sums fuse differently). The leapfrog's
 * two passes come in every variant; the other integrators' combined passes carry every term. */
#define PASS_KIND(flags) ((flags) & (SOL_MOMENTUM | SOL_CONTINUITY | SOL_SMOOTHING))

/* Per-thread copy of one cell's candidates: positions relative to the cell centre (float32,
 * periodic shifts applied), the pair data and the products the terms use (p/rho^2 and m/rho,
 * formed once per cell rather than once per pair), padded to whole vectors with far-away
 * zero-mass entries (the kernel is exactly zero there). */
#define CAND_FIELDS 12
typedef struct {
    size_t n, cap;
    float *x[3], *v[3], *ir, *m, *rhod, *p, *pr, *vol;
    float *block;
    float *vk;     /* PH_VIS: one particle's mask over the candidates (vis_mask) */
    vis_face *vf;  /* PH_VIS: the cell's two-sided faces (vis_cell_faces) */
    size_t vkcap, vfcap;
} pair_cands;

static int cands_grow(pair_cands *c, size_t need) {
    if (need <= c->cap) return 0;
    size_t cap = (need + need / 2 + PAIR_VEC) / PAIR_VEC * PAIR_VEC; /* arrays 64-byte aligned */
    float *b = aligned_alloc(64, CAND_FIELDS * cap * sizeof(float));
    if (!b) return -1;
    free(c->block);
    c->block = b;
    c->cap = cap;
    float **arr[CAND_FIELDS] = {&c->x[0], &c->x[1], &c->x[2], &c->v[0], &c->v[1], &c->v[2],
                                &c->ir,   &c->m,    &c->rhod, &c->p,    &c->pr,   &c->vol};
    for (int f = 0; f < CAND_FIELDS; f++) *arr[f] = b + (size_t)f * cap;
    return 0;
}

/* Room for a masked cell: the mask over c->n candidates and nf faces; 0 or -1. */
static int cands_vis_room(pair_cands *c, size_t nf) {
    if (c->vkcap < c->cap) {
        float *k = aligned_alloc(64, c->cap * sizeof(float));
        if (!k) return -1;
        free(c->vk);
        c->vk = k;
        c->vkcap = c->cap;
    }
    if (c->vfcap < nf) {
        vis_face *f = malloc(nf * sizeof *f);
        if (!f) return -1;
        free(c->vf);
        c->vf = f;
        c->vfcap = nf;
    }
    return 0;
}

static void cands_free(pair_cands *c) {
    free(c->block);
    free(c->vk);
    free(c->vf);
}

/* Copies the candidates of ranges rg[0 .. nr) into c, with positions relative to xc, and pads
 * them to a multiple of PAIR_VEC. Only the fields a pass reads are filled: momentum m, 1/rho,
 * p/rho^2; continuity m (and m/rho, rho - rho0 for delta-SPH); smoothing m/rho, p. Returns 0
 * or -1. */
static inline __attribute__((always_inline)) int cands_load(const solver *s, pair_cands *c,
                                                            const nb_range *rg, int nr,
                                                            const double xc[3], const int flags,
                                                            const int dim) {
    size_t n = 0;
    for (int q = 0; q < nr; q++) n += rg[q].j1 - rg[q].j0;
    size_t np = (n + PAIR_VEC - 1) / PAIR_VEC * PAIR_VEC;
    if (cands_grow(c, np)) return -1;
    const sol_pairdata *pd = &s->pd;
    const int mom = flags & SOL_MOMENTUM, con = (flags & SOL_CONTINUITY) && (flags & PH_DELTA);
    const int vol = con || (flags & SOL_SMOOTHING), pres = flags & SOL_SMOOTHING;
    size_t k = 0;
    for (int q = 0; q < nr; q++) {
        size_t j0 = rg[q].j0, len = rg[q].j1 - j0;
        /* short ranges (a row of 3 cells): plain loops, not memcpy calls */
        for (int a = 0; a < dim; a++) {
            const double *X = s->ps.x[a] + j0;
            const float *V = pd->v[a] + j0;
            double o = rg[q].sh[a] - xc[a];
            float *dx = c->x[a] + k, *dv = c->v[a] + k;
#pragma omp simd
            for (size_t j = 0; j < len; j++) {
                dx[j] = (float)(X[j] + o);
                dv[j] = V[j];
            }
        }
        const float *M = pd->m + j0, *IR = pd->ir + j0, *P = pd->p + j0, *RD = pd->rhod + j0;
        float *dm = c->m + k, *dir = c->ir + k, *dpr = c->pr + k, *dvol = c->vol + k;
        float *drd = c->rhod + k, *dp = c->p + k;
#pragma omp simd
        for (size_t j = 0; j < len; j++) {
            dm[j] = M[j];
            if (mom) {
                dir[j] = IR[j];
                dpr[j] = P[j] * IR[j] * IR[j];
            }
            if (vol) dvol[j] = M[j] * IR[j];
            if (con) drd[j] = RD[j];
            if (pres) dp[j] = P[j];
        }
        k += len;
    }
    for (; k < np; k++) { /* padding: 1e6 m away, zero mass and volume */
        for (int a = 0; a < 3; a++) {
            c->x[a][k] = a == 0 ? 1e6f : 0;
            c->v[a][k] = 0;
        }
        c->ir[k] = c->m[k] = c->rhod[k] = c->p[k] = c->pr[k] = c->vol[k] = 0;
    }
    c->n = np;
    return 0;
}

/* the sums of one particle over its candidates */
typedef struct {
    float ax, ay, az, dr, gm, spp, sux, suy, suz;
    long pairs;
} pair_sums;

/* the sums over one particle's candidates, kept per lane until the end */
enum { S_AX, S_AY, S_AZ, S_DR, S_GM, S_SPP, S_SUX, S_SUY, S_SUZ, S_NP, S_N };

/* a[0] + ... + a[PAIR_VEC - 1] by halving, in registers (GCC vector extensions: any target).
 * GCC's own omp simd reduction ends each loop with a chain of 16 dependent scalar adds per sum,
 * which measured as ~15 % of a 2D pass; the halving is 4 shuffles and adds. */
typedef float lanes_v __attribute__((vector_size(PAIR_VEC * sizeof(float)), may_alias));
typedef int lanes_i __attribute__((vector_size(PAIR_VEC * sizeof(int))));
static inline __attribute__((always_inline)) float lanes_sum(const float *a) {
    lanes_v v = *(const lanes_v *)a;
    v += __builtin_shuffle(v, (lanes_i){8, 9, 10, 11, 12, 13, 14, 15, 0, 0, 0, 0, 0, 0, 0, 0});
    v += __builtin_shuffle(v, (lanes_i){4, 5, 6, 7, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0});
    v += __builtin_shuffle(v, (lanes_i){2, 3, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0});
    v += __builtin_shuffle(v, (lanes_i){1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0});
    return v[0];
}

/* The terms of particle i (position xi relative to the cell centre) over the candidates c; with
 * PH_VIS, each candidate's mass and volume times its mask c->vk (vis_mask). */
static inline __attribute__((always_inline)) void pair_terms(const solver *s, size_t i,
                                                             const float xi[3],
                                                             const pair_cands *c,
                                                             const int flags, const int dim,
                                                             const int kt, pair_sums *out) {
    const sol_pairdata *pd = &s->pd;
    const kern *k = &s->par.k;
    const float inv_h = (float)k->inv_h, h = (float)k->h, eta2 = 0.01f * h * h;
    const float R2 = (float)(s->par.R * s->par.R);
    const float sdwr = (float)(k->sigma * k->inv_h * k->inv_h), sw = (float)k->sigma;
    /* Monaghan's Pi_ij = -alpha c0 h mu_ij / rho_mean with 1/rho_mean taken as the mean of
     * 1/rho_i and 1/rho_j (no division per pair; equal to 2/(rho_i + rho_j) to second order in
     * the density difference): alpha_c carries the mean's 1/2 */
    const float alpha_c = (float)(0.5 * s->par.alpha * s->par.c0 * s->par.h);
    const float nu = (float)s->par.nu;
    const float delta_c = (float)(2 * s->par.delta * s->par.h * s->par.c0);
    const float hyd = (float)(s->par.rho0 / (s->par.c0 * s->par.c0));
    const float g0 = (float)s->par.g[0], g1 = (float)s->par.g[1], g2 = (float)s->par.g[2];
    const float vi0 = pd->v[0][i], vi1 = pd->v[1][i], vi2 = dim == 3 ? pd->v[2][i] : 0;
    const float iri = pd->ir[i], rdi = pd->rhod[i], pi = pd->p[i], pri = pi * iri * iri;
    const float xi0 = xi[0], xi1 = xi[1], xi2 = xi[2];
    const size_t nc = c->n;
    float acc[S_N][PAIR_VEC] __attribute__((aligned(64))) = {{0}};
    for (size_t j0 = 0; j0 < nc; j0 += PAIR_VEC) {
        const float *restrict X = c->x[0] + j0, *restrict Y = c->x[1] + j0;
        const float *restrict Z = (dim == 3 ? c->x[2] : c->x[0]) + j0;
        const float *restrict V0 = c->v[0] + j0, *restrict V1 = c->v[1] + j0;
        const float *restrict V2 = (dim == 3 ? c->v[2] : c->v[0]) + j0;
        const float *restrict IR = c->ir + j0, *restrict M = c->m + j0;
        const float *restrict RD = c->rhod + j0, *restrict P = c->p + j0;
        const float *restrict PR = c->pr + j0, *restrict VOL = c->vol + j0;
        const float *restrict VK = (flags & PH_VIS ? c->vk : c->m) + j0;
#pragma omp simd aligned(X, Y, Z, V0, V1, V2, IR, M, RD, P, PR, VOL, VK : 64)
        for (int j = 0; j < PAIR_VEC; j++) {
            const float mj = flags & PH_VIS ? M[j] * VK[j] : M[j];
            float rx = xi0 - X[j], ry = xi1 - Y[j], rz = dim == 3 ? xi2 - Z[j] : 0;
            float r2 = rx * rx + ry * ry + rz * rz;
            float r = sqrtf(r2);
            float hr = h / (r > 1e-30f ? r : 1e-30f), q = r * inv_h;
            float dwr = sdwr * kern_dwrq_f(kt, 1, q, hr, 1); /* zero for q >= 2 */
            float vx = vi0 - V0[j], vy = vi1 - V1[j], vz = dim == 3 ? vi2 - V2[j] : 0;
            float vr = vx * rx + vy * ry + vz * rz;
            if (flags & SOL_MOMENTUM) {
                float f = -(pri + PR[j]);
                float ir2 = 1 / (r2 + eta2), irho = iri + IR[j];
                if (flags & PH_ALPHA) {
                    /* Monaghan: approaching pairs (vr < 0) */
                    float mu = (vr < 0 ? vr : 0) * ir2;
                    f = alpha_c * mu * irho + f;
                }
                f *= mj * dwr;
                acc[S_AX][j] += f * rx;
                acc[S_AY][j] += f * ry;
                if (dim == 3) acc[S_AZ][j] += f * rz;
                if (flags & PH_NU) { /* Morris */
                    float fv = nu * mj * irho * dwr * r2 * ir2;
                    acc[S_AX][j] += fv * vx;
                    acc[S_AY][j] += fv * vy;
                    if (dim == 3) acc[S_AZ][j] += fv * vz;
                }
                acc[S_NP][j] += r2 < R2 ? (flags & PH_VIS ? VK[j] : 1.0f) : 0.0f;
            }
            if (flags & SOL_CONTINUITY) {
                float d = mj * vr;
                if (flags & PH_DELTA) {
                    float gr = g0 * rx + g1 * ry + (dim == 3 ? g2 * rz : 0);
                    float rhot = (RD[j] - rdi) + hyd * gr;
                    d -= delta_c * (flags & PH_VIS ? VOL[j] * VK[j] : VOL[j]) * rhot;
                }
                acc[S_DR][j] += dwr * d;
            }
            if (flags & SOL_SMOOTHING) {
                float wv = sw * kern_wq_f(kt, 1, q) * (flags & PH_VIS ? VOL[j] * VK[j] : VOL[j]);
                acc[S_GM][j] += wv;
                acc[S_SPP][j] += wv * (P[j] - pi);
                acc[S_SUX][j] -= wv * vx;
                acc[S_SUY][j] -= wv * vy;
                if (dim == 3) acc[S_SUZ][j] -= wv * vz;
            }
        }
    }
    pair_sums o = {0};
    if (flags & SOL_MOMENTUM) {
        o.ax = lanes_sum(acc[S_AX]);
        o.ay = lanes_sum(acc[S_AY]);
        if (dim == 3) o.az = lanes_sum(acc[S_AZ]);
        o.pairs = (long)lanes_sum(acc[S_NP]);
    }
    if (flags & SOL_CONTINUITY) o.dr = lanes_sum(acc[S_DR]);
    if (flags & SOL_SMOOTHING) {
        o.gm = lanes_sum(acc[S_GM]);
        o.spp = lanes_sum(acc[S_SPP]);
        o.sux = lanes_sum(acc[S_SUX]);
        o.suy = lanes_sum(acc[S_SUY]);
        if (dim == 3) o.suz = lanes_sum(acc[S_SUZ]);
    }
    *out = o;
}

/* Particle i's frontier terms (double, the boundary method's: wall.h) on top of its pair
 * sums, stored into the derived arrays. */
static inline __attribute__((always_inline)) void particle_finish(solver *s, size_t i,
                                                                  const int flags, const int dim,
                                                                  const pair_sums *ps_) {
    double acc[3] = {ps_->ax, ps_->ay, ps_->az}, su[3] = {ps_->sux, ps_->suy, ps_->suz};
    double dr = ps_->dr, gm = ps_->gm, spp = ps_->spp;
    wall_particle_add(s, i, flags, dim, acc, &dr, &gm, &spp);
    if (flags & SOL_MOMENTUM)
        for (int a = 0; a < dim; a++) s->a[a][i] = acc[a] + s->par.g[a] + s->par.fb[a];
    if (flags & SOL_CONTINUITY) s->drho[i] = dr;
    if (flags & SOL_SMOOTHING) {
        s->gam[i] = gm;
        s->sp[i] = spp;
        for (int a = 0; a < dim; a++) s->su[a][i] = su[a];
    }
}

/* the first cell whose particles reach past index i (start[c + 1] > i) */
static size_t first_cell_after(const cells_grid *g, size_t i) {
    size_t lo = 0, hi = g->ncell; /* start[hi] = n > i */
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (g->start[mid + 1] > i) hi = mid;
        else lo = mid + 1;
    }
    return lo;
}

/* Particles i0 .. i1 - 1, cell by cell: the cell's candidates are copied once into cand, then
 * every particle of the cell runs over them (with PH_VIS, in a cell marked for the mask, after
 * its mask over them). Returns the pair interactions of a momentum pass (neighbours within R
 * and not hidden, self excluded), else 0; -1 when out of memory. */
static inline __attribute__((always_inline)) double pass_block(solver *s, size_t i0, size_t i1,
                                                               pair_cands *cand, const int flags,
                                                               const int dim, const int kt) {
    const cells_grid *g = &s->grid;
    double np = 0;
    nb_range rg[27];
    for (size_t c = first_cell_after(g, i0); c < g->ncell && g->start[c] < i1; c++) {
        size_t a = g->start[c] > i0 ? g->start[c] : i0;
        size_t b = g->start[c + 1] < i1 ? g->start[c + 1] : i1;
        if (a >= b) continue;
        double xc[3];
        int nr = cell_ranges(g, dim, c, rg, xc);
        if (cands_load(s, cand, rg, nr, xc, flags, dim)) return -1;
        int nvf = 0;
        if ((flags & PH_VIS) && s->vis.cell[c]) {
            if (cands_vis_room(cand, (size_t)s->vis.maxlist)) return -1;
            nvf = vis_cell_faces(s, c, xc, cand->vf);
        }
        for (size_t i = a; i < b; i++) {
            float xi[3] = {0, 0, 0};
            for (int d = 0; d < dim; d++) xi[d] = (float)(s->ps.x[d][i] - xc[d]);
            pair_sums sum;
            if ((flags & PH_VIS) && nvf) {
                vis_mask(cand->vf, nvf, xi, cand->x[0], cand->x[1], cand->x[2], cand->n, dim,
                         cand->vk);
                pair_terms(s, i, xi, cand, flags, dim, kt, &sum);
            } else {
                pair_terms(s, i, xi, cand, flags & ~PH_VIS, dim, kt, &sum);
            }
            particle_finish(s, i, flags, dim, &sum);
            if (flags & SOL_MOMENTUM) np += (double)(sum.pairs - 1);
        }
    }
    return np;
}

/* One function per (flags, dimension, kernel), cloned per instruction set. Threads take
 * contiguous blocks of particles, cut by measured time (balance_cuts: a near-wall particle adds its
 * SA terms and one at the free surface has fewer candidates, so equal counts are not equal
 * work, 10 % apart on the 2D dam break), and claim them in chunks, so that a thread done early
 * takes over the end of another's block (balance_span_claim). A dynamic schedule over the whole
 * range moved particle data between the cores' caches every pass and was measured no faster
 * on 2 threads than on 1. */
#define PAIR_PASS(NAME, FLAGS, DIM, KT)                                                        \
    SPATE_HOT static double NAME##_block(solver *s, size_t i0, size_t i1, pair_cands *cand) {  \
        return pass_block(s, i0, i1, cand, (FLAGS), DIM, KT);                                  \
    }                                                                                          \
    static double NAME(solver *s) {                                                            \
        double np = 0, tm[SOL_MAX_THREADS] = {0};                                              \
        size_t done[SOL_MAX_THREADS] = {0};                                                    \
        balance_span sp[SOL_MAX_THREADS];                                                          \
        int err = 0, nt = balance_threads();                                                       \
        double *cut = balance_cuts(s, PASS_KIND(FLAGS), nt);                                       \
        if (!cut) return -1;                                                                   \
        size_t n = s->ps.n;                                                                    \
        balance_spans_start(sp, cut, nt, n);                                                       \
        _Pragma("omp parallel num_threads(nt) reduction(+ : np, err)") {                       \
            int t = omp_get_thread_num();                                                      \
            double w0 = omp_get_wtime();                                                       \
            pair_cands cand = {0};                                                             \
            size_t i0, i1;                                                                     \
            while (!err && balance_span_claim(sp, nt, &i0, &i1)) {                                 \
                double k = NAME##_block(s, i0, i1, &cand);                                     \
                if (k < 0) err = 1;                                                            \
                else np += k;                                                                  \
                done[t] += i1 - i0;                                                            \
            }                                                                                  \
            cands_free(&cand);                                                                 \
            tm[t] = omp_get_wtime() - w0;                                                      \
        }                                                                                      \
        balance_adjust(cut, tm, done, n, nt);                                                   \
        return err ? -1 : np;                                                                  \
    }

/* the passes the integrators use, for 2D/3D and each kernel, with the mask (VIS = PH_VIS) or
 * without it (VIS = 0); ph: the PH_ bits of the variants that are on (s->par.ph) */
#define PAIR_DIM_KERNEL(DIM, KT, SUF, VIS)                                                     \
    PAIR_PASS(pass_m_##SUF, SOL_MOMENTUM | VIS, DIM, KT)                                       \
    PAIR_PASS(pass_mn_##SUF, SOL_MOMENTUM | PH_NU | VIS, DIM, KT)                              \
    PAIR_PASS(pass_ma_##SUF, SOL_MOMENTUM | PH_ALPHA | VIS, DIM, KT)                           \
    PAIR_PASS(pass_mna_##SUF, SOL_MOMENTUM | PH_NU | PH_ALPHA | VIS, DIM, KT)                  \
    PAIR_PASS(pass_cs_##SUF, SOL_CONTINUITY | SOL_SMOOTHING | VIS, DIM, KT)                    \
    PAIR_PASS(pass_csd_##SUF, SOL_CONTINUITY | SOL_SMOOTHING | PH_DELTA | VIS, DIM, KT)        \
    PAIR_PASS(pass_c_##SUF, SOL_CONTINUITY | PH_ALL | VIS, DIM, KT)                            \
    PAIR_PASS(pass_mc_##SUF, SOL_MOMENTUM | SOL_CONTINUITY | PH_ALL | VIS, DIM, KT)            \
    PAIR_PASS(pass_mcs_##SUF, SOL_MOMENTUM | SOL_CONTINUITY | SOL_SMOOTHING | PH_ALL | VIS,    \
              DIM, KT)                                                                         \
    static double pass_##SUF(solver *s, int flags, int ph) {                                   \
        switch (flags) {                                                                       \
        case SOL_MOMENTUM:                                                                     \
            switch (ph & (PH_NU | PH_ALPHA)) {                                                 \
            case 0: return pass_m_##SUF(s);                                                    \
            case PH_NU: return pass_mn_##SUF(s);                                               \
            case PH_ALPHA: return pass_ma_##SUF(s);                                            \
            default: return pass_mna_##SUF(s);                                                 \
            }                                                                                  \
        case SOL_CONTINUITY | SOL_SMOOTHING:                                                   \
            return ph & PH_DELTA ? pass_csd_##SUF(s) : pass_cs_##SUF(s);                       \
        case SOL_CONTINUITY: return pass_c_##SUF(s);                                           \
        case SOL_MOMENTUM | SOL_CONTINUITY: return pass_mc_##SUF(s);                           \
        case SOL_MOMENTUM | SOL_CONTINUITY | SOL_SMOOTHING: return pass_mcs_##SUF(s);          \
        default: return -1;                                                                    \
        }                                                                                      \
    }

PAIR_DIM_KERNEL(2, KERN_CUBIC, 2c, 0)
PAIR_DIM_KERNEL(3, KERN_CUBIC, 3c, 0)
PAIR_DIM_KERNEL(2, KERN_WENDLAND, 2w, 0)
PAIR_DIM_KERNEL(3, KERN_WENDLAND, 3w, 0)
PAIR_DIM_KERNEL(2, KERN_CUBIC, 2cv, PH_VIS)
PAIR_DIM_KERNEL(3, KERN_CUBIC, 3cv, PH_VIS)
PAIR_DIM_KERNEL(2, KERN_WENDLAND, 2wv, PH_VIS)
PAIR_DIM_KERNEL(3, KERN_WENDLAND, 3wv, PH_VIS)

int interact_alloc(solver *s) {
    size_t n = s->ps.cap + 1;
    sol_pairdata *pd = &s->pd;
    pd->block = calloc(7 * n, sizeof(float));
    if (!pd->block) {
        log_error("out of memory for the pair data of %zu particles", s->ps.n);
        return -1;
    }
    float **arr[7] = {&pd->v[0], &pd->v[1], &pd->v[2], &pd->ir, &pd->m, &pd->rhod, &pd->p};
    for (int f = 0; f < 7; f++) *arr[f] = pd->block + (size_t)f * n;
    return 0;
}

void interact_free(solver *s) {
    free(s->pd.block);
    memset(&s->pd, 0, sizeof s->pd);
}

/* the float32 factors the pair terms read, for particles i0 .. i1 - 1: v, 1/rho, m,
 * rho - rho0, p (a streaming loop, balance_stream_for) */
SPATE_HOT static void interact_refresh_range(solver *s, size_t i0, size_t i1, void *arg) {
    (void)arg;
    const part_set *ps = &s->ps;
    sol_pairdata *pd = &s->pd;
    const double rho0 = s->par.rho0;
    const double *rho = ps->rho, *mass = ps->mass, *p = ps->p;
    float *ir = pd->ir, *m = pd->m, *rhod = pd->rhod, *pf = pd->p;
    for (int a = 0; a < s->par.dim; a++) {
        const double *V = ps->v[a];
        float *F = pd->v[a];
#pragma omp simd
        for (size_t i = i0; i < i1; i++) F[i] = (float)V[i];
    }
#pragma omp simd
    for (size_t i = i0; i < i1; i++) {
        ir[i] = (float)(1 / rho[i]);
        m[i] = (float)mass[i];
        rhod[i] = (float)(rho[i] - rho0);
        pf[i] = (float)p[i];
    }
}

/* the passes of each kernel (enum kern_type, the kernel rows of the physics table) in 2D and
 * 3D, without and with the visibility mask */
typedef double (*pair_pass_fn)(solver *s, int flags, int ph);
static const pair_pass_fn pair_passes[2][2][KERN_N] = {
    {{[KERN_CUBIC] = pass_2c, [KERN_WENDLAND] = pass_2w},
     {[KERN_CUBIC] = pass_3c, [KERN_WENDLAND] = pass_3w}},
    {{[KERN_CUBIC] = pass_2cv, [KERN_WENDLAND] = pass_2wv},
     {[KERN_CUBIC] = pass_3cv, [KERN_WENDLAND] = pass_3wv}},
};

/* The pass of the given flags, specialised for the variants that are on (s->par.ph), the
 * kernel, the dimension and, when a face is seen from both sides (s->vis.non), the mask. */
static double interact_passes(solver *s, int flags) {
    double np = pair_passes[s->vis.non != 0][s->par.dim == 3][s->par.k.type](s, flags, s->par.ph);
    if (np < 0) log_error("out of memory in the pair loop (%zu particles)", s->ps.n);
    else if (flags & SOL_MOMENTUM) bed_add(s);
    return np;
}

double interact(solver *s, int flags) {
    if (balance_stream_for(s, interact_refresh_range, NULL)) {
        log_error("out of memory preparing the pair loop (%zu particles)", s->ps.n);
        return -1;
    }
    return interact_passes(s, flags);
}

double interact_same_state(solver *s, int flags) {
    return interact_passes(s, flags);
}
