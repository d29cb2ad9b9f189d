/* Background grid: cells of side >= R = 2h over the domain box, a stable counting sort of the
 * particles by cell every step, and the faces each cell can see. */
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "log.h"
#include "simd.h"
#include "solver.h"

/* domain box: the case's [domain] box, or the walls' and particles' bounding box with a margin
 * of 2R, and three times its height above it (room for run-up jets: the Lobovsky impact throws
 * water more than twice the tank height); periodic axes are exactly their period. */
static void grid_domain(solver *s, double lo[3], double hi[3]) {
    const case_t *c = &s->cs;
    int dim = s->dim;
    for (int a = 0; a < 3; a++) {
        lo[a] = INFINITY;
        hi[a] = -INFINITY;
    }
    for (size_t v = 0; v < s->bnd.nv; v++)
        for (int a = 0; a < dim; a++) {
            lo[a] = fmin(lo[a], s->bnd.vert[3 * v + a]);
            hi[a] = fmax(hi[a], s->bnd.vert[3 * v + a]);
        }
    for (size_t i = 0; i < s->ps.n; i++)
        for (int a = 0; a < dim; a++) {
            lo[a] = fmin(lo[a], s->ps.x[a][i]);
            hi[a] = fmax(hi[a], s->ps.x[a][i]);
        }
    double height = hi[s->vert] - lo[s->vert];
    for (int a = 0; a < dim; a++) {
        lo[a] -= 2 * s->R;
        hi[a] += 2 * s->R;
    }
    hi[s->vert] += 3 * height;
    if (c->has_box)
        for (int a = 0; a < dim; a++) {
            lo[a] = c->box_lo[a];
            hi[a] = c->box_hi[a];
        }
    for (int a = 0; a < dim; a++)
        if (c->periodic[a]) {
            lo[a] = c->periodic_lo[a];
            hi[a] = c->periodic_hi[a];
        }
    for (int a = dim; a < 3; a++) lo[a] = hi[a] = 0;
}

int grid_setup(solver *s) {
    sol_grid *g = &s->grid;
    memset(g, 0, sizeof *g);
    g->dim = s->dim;
    grid_domain(s, g->lo, g->hi);
    g->ncell = 1;
    for (int a = 0; a < 3; a++) {
        g->periodic[a] = a < s->dim && s->cs.periodic[a];
        if (g->periodic[a]) g->any_periodic = 1;
        if (a >= s->dim) {
            g->n[a] = 1;
            g->cs[a] = g->inv_cs[a] = 1;
            continue;
        }
        double L = g->hi[a] - g->lo[a];
        g->n[a] = (int)floor(L / s->R);
        if (g->n[a] < 1) g->n[a] = 1;
        if (g->periodic[a] && g->n[a] < 3) {
            log_error("%s: periodic axis %c: period %.6g m is shorter than 3 kernel radii (%.6g m)",
                      s->case_path, 'x' + a, L, 3 * s->R);
            return -1;
        }
        if ((double)g->ncell * g->n[a] > 2e9) {
            log_error("%s: domain box too large for the cell grid (%g cells)", s->case_path,
                      (double)g->ncell * g->n[a]);
            return -1;
        }
        g->cs[a] = L / g->n[a];
        g->inv_cs[a] = g->n[a] / L;
        g->ncell *= (size_t)g->n[a];
    }
    if (s->ps.cap >= UINT32_MAX) {
        log_error("%s: %zu particles: the cell grid counts them in 32 bits", s->case_path,
                  s->ps.cap);
        return -1;
    }
    g->start = calloc(g->ncell + 1, sizeof(uint32_t));
    g->fstart = calloc(g->ncell + 1, sizeof(uint32_t));
    g->act_n = SIZE_MAX; /* the first sort fills every cell's start */
    if (!g->start || !g->fstart) {
        log_error("out of memory for %zu cells", g->ncell);
        return -1;
    }
    log_info("grid: %d x %d x %d cells of %.4g m, domain [%.4g, %.4g] x [%.4g, %.4g] x [%.4g, %.4g]",
             g->n[0], g->n[1], g->n[2], g->cs[0], g->lo[0], g->hi[0], g->lo[1], g->hi[1], g->lo[2],
             g->hi[2]);
    return 0;
}

void grid_free(sol_grid *g) {
    free(g->start);
    free(g->cell_of);
    free(g->perm);
    free(g->fstart);
    free(g->fidx);
    free(g->fcell);
    for (int t = 0; t < g->nhist; t++) {
        free(g->hist[t].h);
        free(g->hist[t].mv);
    }
    free(g->hist);
    memset(g, 0, sizeof *g);
}

/* The per-particle double arrays the sort must carry along (the state, and Heun's stage
 * copies while they hold one), into fld; returns their count. */
enum { GRID_FIELDS_MAX = 24 };
static int grid_fields(solver *s, double **fld[GRID_FIELDS_MAX]) {
    part_set *ps = &s->ps;
    int nf = 0;
    for (int a = 0; a < s->dim; a++) {
        fld[nf++] = &ps->x[a];
        fld[nf++] = &ps->v[a];
    }
    fld[nf++] = &ps->rho;
    fld[nf++] = &ps->p;
    fld[nf++] = &ps->mass;
    if (s->stage_live) {
        for (int a = 0; a < s->dim; a++) {
            fld[nf++] = &s->x0[a];
            fld[nf++] = &s->v0[a];
            fld[nf++] = &s->a0[a];
        }
        fld[nf++] = &s->rho0v;
        fld[nf++] = &s->drho0;
    }
    return nf;
}

/* Room for need entries in the buffer *buf of *cap (grown by a quarter and kept: the sort's
 * per-thread sizes drift slowly); 0 or -1 when out of memory. */
static int grid_u32_room(uint32_t **buf, size_t *cap, size_t need) {
    if (need <= *cap) return 0;
    uint32_t *b = realloc(*buf, (need + need / 4 + 16) * sizeof(uint32_t));
    if (!b) return -1;
    *buf = b;
    *cap = need + need / 4 + 16;
    return 0;
}

/* Room in H's list of moved slots for a block of m particles; 0 or -1. */
static int grid_moved_cap(struct grid_hist *H, size_t m) { return grid_u32_room(&H->mv, &H->mvcap, m); }

/* The spare arrays, as long as the arrays they swap with (ps->cap: the sort keeps it); 0 or
 * -1 when out of memory. */
static int grid_spares(solver *s, size_t n) {
    size_t cap = s->ps.cap > n ? s->ps.cap : n;
    for (int k = 0; k < SOL_SPARES; k++)
        if (!s->alt_f64[k] && !(s->alt_f64[k] = malloc((cap + 1) * sizeof(double)))) return -1;
    if ((!s->alt_id && !(s->alt_id = malloc((cap + 1) * sizeof(int32_t)))) ||
        (!s->alt_kind && !(s->alt_kind = malloc(cap + 1))))
        return -1;
    return 0;
}

/* Where thread H (block i0 ..) keeps field f of its m moved particles: in its own block's part
 * of the spares, SOL_SPARES fields side by side and the rest in rows after them, so it fits
 * when m rows of ceil(nf / SOL_SPARES) fit in the block (grid_sort checks). */
static inline double *grid_moved_slot(solver *s, size_t i0, size_t m, int f) {
    return s->alt_f64[f % SOL_SPARES] + i0 + (size_t)(f / SOL_SPARES) * m;
}

/* The moved particles' state, gathered from their old slots perm[j] into the scratch; nothing
 * is written in place, so every thread gathers before any puts back. */
static void grid_moved_gather(solver *s, const struct grid_hist *H, size_t i0,
                              double **const *fld, int nf) {
    const uint32_t *perm = s->grid.perm, *mv = H->mv;
    size_t m = H->nmv;
    for (int f = 0; f < nf; f++) {
        const double *S = *fld[f];
        double *D = grid_moved_slot(s, i0, m, f);
        for (size_t k = 0; k < m; k++) D[k] = S[perm[mv[k]]];
    }
    int32_t *vid = s->alt_id + i0;
    uint8_t *vkind = s->alt_kind + i0;
    for (size_t k = 0; k < m; k++) {
        vid[k] = s->ps.id[perm[mv[k]]];
        vkind[k] = s->ps.kind[perm[mv[k]]];
    }
}

/* ... and written to their new slots (after every thread's gather) */
static void grid_moved_put(solver *s, const struct grid_hist *H, size_t i0, double **const *fld,
                           int nf) {
    const uint32_t *mv = H->mv;
    size_t m = H->nmv;
    for (int f = 0; f < nf; f++) {
        double *D = *fld[f];
        const double *S = grid_moved_slot(s, i0, m, f);
        for (size_t k = 0; k < m; k++) D[mv[k]] = S[k];
    }
    const int32_t *vid = s->alt_id + i0;
    const uint8_t *vkind = s->alt_kind + i0;
    for (size_t k = 0; k < m; k++) {
        s->ps.id[mv[k]] = vid[k];
        s->ps.kind[mv[k]] = vkind[k];
    }
}

/* Gathers every per-particle state array into the sorted order, one array at a time into one
 * of SOL_SPARES spare buffers; the gathered array swaps with the spare, which then holds the
 * old order of that array and becomes the spare of a later field. The gathers of SOL_SPARES
 * fields in a row are independent, so they run without a barrier between them; a barrier
 * comes only before a spare is reused (after every SOL_SPARES fields: each thread must have
 * read the old array first). 8 bytes per particle per spare (and 5 for id and kind) of
 * scratch rather than a second copy of the whole state (grid_sort has made sure of the spares
 * and listed the fields fld[0 .. nf)). All of it runs in one parallel region
 * with the same static partition as the other particle loops (each thread's particles land
 * in its own core's cache). */
static void grid_permute_all(solver *s, const uint32_t *perm, size_t n, double **const *fld,
                             int nf) {
    part_set *ps = &s->ps;
    /* field f is gathered from src[f] into dst[f]; the array it leaves is the spare of field
     * f + SOL_SPARES */
    const double *src[GRID_FIELDS_MAX];
    double *dst[GRID_FIELDS_MAX];
    for (int f = 0; f < nf; f++) {
        src[f] = *fld[f];
        dst[f] = f < SOL_SPARES ? s->alt_f64[f] : *fld[f - SOL_SPARES];
    }
    const int32_t *id = ps->id;
    const uint8_t *kind = ps->kind;
    int32_t *did = s->alt_id;
    uint8_t *dkind = s->alt_kind;
#pragma omp parallel
    {
        size_t i0, i1;
        sol_static_range(n, &i0, &i1);
        for (int f = 0; f < nf; f++) {
            if (f > 0 && f % SOL_SPARES == 0) {
#pragma omp barrier
            }
            const double *S = src[f];
            double *D = dst[f];
            for (size_t i = i0; i < i1; i++) D[i] = S[perm[i]];
        }
        for (size_t i = i0; i < i1; i++) {
            did[i] = id[perm[i]];
            dkind[i] = kind[perm[i]];
        }
    }
    /* the last SOL_SPARES old arrays are the spares for the next sort */
    for (int f = 0; f < nf; f++) *fld[f] = dst[f];
    for (int k = 0; k < SOL_SPARES && k < nf; k++) s->alt_f64[k] = (double *)src[nf - 1 - k];
    s->alt_id = ps->id;
    ps->id = did;
    s->alt_kind = ps->kind;
    ps->kind = dkind;
}

/* Cells below the particles' lowest cell start at 0 and those above their highest at n, so only
 * the cells in between (the active range lo .. hi) are counted and summed each step; the rest of
 * start[] is rewritten only where the active range moved, or everywhere when n changed. */
static void grid_fill_outside(sol_grid *g, size_t lo, size_t hi, size_t n) {
    if (n != g->act_n) {
        for (size_t c = 0; c < lo; c++) g->start[c] = 0;
        for (size_t c = hi + 1; c <= g->ncell; c++) g->start[c] = n;
    } else {
        for (size_t c = g->act_lo; c < lo && c <= g->act_hi; c++) g->start[c] = 0;
        for (size_t c = hi + 1 > g->act_lo ? hi + 1 : g->act_lo; c <= g->act_hi; c++)
            g->start[c] = n;
    }
    g->act_lo = lo;
    g->act_hi = hi;
    g->act_n = n;
}

/* cell_of[i] = grid_cell_of(i) for the particles i0 .. i1 - 1 (one loop per dimension: no
 * branch in the loop) */
SPATE_HOT static void grid_cells_of(sol_grid *g, int dim, double *const x[3], size_t i0,
                                    size_t i1) {
    const double *x0 = x[0], *x1 = x[1], *x2 = x[dim == 3 ? 2 : 1];
    const double l0 = g->lo[0], l1 = g->lo[1], l2 = g->lo[2];
    const double s0 = g->inv_cs[0], s1 = g->inv_cs[1], s2 = g->inv_cs[2];
    const double n0 = g->n[0], n1 = g->n[1], n2 = g->n[2];
    const uint32_t nx = (uint32_t)g->n[0], nxy = (uint32_t)g->n[0] * (uint32_t)g->n[1];
    uint32_t *restrict out = g->cell_of;
    if (dim == 2) {
#pragma omp simd
        for (size_t i = i0; i < i1; i++)
            out[i] = (uint32_t)grid_index_clamp((x1[i] - l1) * s1, n1) * nx +
                     (uint32_t)grid_index_clamp((x0[i] - l0) * s0, n0);
        return;
    }
#pragma omp simd
    for (size_t i = i0; i < i1; i++)
        out[i] = (uint32_t)grid_index_clamp((x2[i] - l2) * s2, n2) * nxy +
                 (uint32_t)grid_index_clamp((x1[i] - l1) * s1, n1) * nx +
                 (uint32_t)grid_index_clamp((x0[i] - l0) * s0, n0);
}

/* Room in H's histogram for len cells; 0 or -1. */
static int grid_hist_room(struct grid_hist *H, size_t len) { return grid_u32_room(&H->h, &H->cap, len); }

/* The end of the run of particles from i (before i1) that share cell[i]: the particles are still
 * in the last step's cell order, so both sorts' passes go one run of one cell at a time. */
static inline size_t grid_run_end(const uint32_t *cell, size_t i, size_t i1) {
    size_t j = i + 1;
    while (j < i1 && cell[j] == cell[i]) j++;
    return j;
}

/* Counts the particles i0 .. i1 - 1 (cells in cell_of) whose cell is one of lo .. lo + len - 1
 * into h[c - lo], a run of one cell at a time (the particles are still in the last step's cell
 * order); returns how many it counted, and the lowest and highest of their cells in *clo, *chi
 * (left as they are when none). */
static size_t grid_count_runs(const sol_grid *g, uint32_t *h, size_t i0, size_t i1, size_t lo,
                              size_t len, size_t *clo, size_t *chi) {
    const uint32_t *cell = g->cell_of;
    size_t cnt = 0;
    for (size_t i = i0; i < i1;) {
        uint32_t c = cell[i];
        size_t j = grid_run_end(cell, i, i1);
        if ((size_t)c - lo < len) {
            h[c - lo] += (uint32_t)(j - i);
            cnt += j - i;
            *clo = c < *clo ? c : *clo;
            *chi = c > *chi ? c : *chi;
        }
        i = j;
    }
    return cnt;
}

/* Thread t's histogram for the global sort: the cells of its particles i0 .. i1 - 1 (already
 * in cell_of), counted over the slice of cells they occupy. Returns 0 or -1 when out of
 * memory. */
static int grid_hist_count(sol_grid *g, struct grid_hist *H, size_t i0, size_t i1) {
    const uint32_t *cell = g->cell_of;
    uint32_t lo = UINT32_MAX, hi = 0;
#pragma omp simd reduction(min : lo) reduction(max : hi)
    for (size_t i = i0; i < i1; i++) {
        lo = cell[i] < lo ? cell[i] : lo;
        hi = cell[i] > hi ? cell[i] : hi;
    }
    H->lo = i0 < i1 ? lo : g->ncell;
    H->hi = hi;
    if (i0 >= i1) return 0; /* hi < lo: empty */
    size_t len = (size_t)hi - lo + 1, clo = lo, chi = hi;
    if (grid_hist_room(H, len)) return -1;
    memset(H->h, 0, len * sizeof(uint32_t));
    grid_count_runs(g, H->h, i0, i1, lo, len, &clo, &chi);
    return 0;
}

/* Slots for the particles i0 .. i1 - 1 whose cell is one of lo .. lo + len - 1, from the
 * cursors h[c - lo] (each cell's next slot), into perm, a run of one cell at a time; the slots
 * whose particle changes are listed in H->mv (grid_move_in_place). */
static void grid_scatter(sol_grid *g, struct grid_hist *H, uint32_t *h, size_t i0, size_t i1,
                         size_t lo, size_t len) {
    const uint32_t *cell = g->cell_of;
    uint32_t *perm = g->perm, *mv = H->mv;
    size_t k = 0;
    for (size_t i = i0; i < i1;) {
        uint32_t c = cell[i];
        size_t j = grid_run_end(cell, i, i1);
        if ((size_t)c - lo < len) {
            uint32_t dst = h[c - lo];
            for (; i < j; i++, dst++) {
                perm[dst] = (uint32_t)i;
                mv[k] = dst;
                k += dst != i;
            }
            h[c - lo] = dst;
        }
        i = j;
    }
    H->nmv = k;
}

/* The end of both sorts, inside their parallel region, for the thread of H: when every
 * thread's moved particles fit in its part of the spares (slots base .. base + len - 1, ok
 * set), they are gathered there and, after every thread's gather, put in their new slots;
 * otherwise *whole is set and the caller gathers whole arrays after the region. The time spent
 * gathering and putting (not waiting) is added to *busy. */
static void grid_move_in_place(solver *s, const struct grid_hist *H, size_t base, size_t len,
                               int ok, double **const *fld, int nf, int *whole, double *busy) {
    if (!ok || H->nmv * (size_t)((nf + SOL_SPARES - 1) / SOL_SPARES) > len) {
#pragma omp atomic write
        *whole = 1;
    }
#pragma omp barrier
    int w;
#pragma omp atomic read
    w = *whole;
    if (w) return;
    double w0 = omp_get_wtime();
    grid_moved_gather(s, H, base, fld, nf);
    *busy += omp_get_wtime() - w0;
#pragma omp barrier
    w0 = omp_get_wtime();
    grid_moved_put(s, H, base, fld, nf);
    *busy += omp_get_wtime() - w0;
}

/* Cells c0 .. c1 - 1 counted in one histogram h (of cells lo ..), the first at slot off: each
 * cell's start, and its count turned into its first slot; returns the slot after them. */
static uint32_t grid_starts_run(uint32_t *start, uint32_t *h, size_t lo, size_t c0, size_t c1,
                                uint32_t off) {
    for (size_t c = c0; c < c1; c++) {
        uint32_t v = h[c - lo];
        h[c - lo] = start[c] = off;
        off += v;
    }
    return off;
}

/* Cells c0 .. c1 - 1 of the global sort, the first at slot off: each cell's start and, over the
 * counts of every histogram that covers it (threads in order: the sort is stable), each
 * thread's first slot in the cell. The chunk is cut into runs of cells covered by the same
 * histograms: a run that no histogram covers is a fill, one covered by a single histogram (the
 * particles come in cell order, so nearly every run) a plain running sum. */
static void grid_starts_chunk(sol_grid *g, int nth, size_t c0, size_t c1, uint32_t off) {
    for (size_t c = c0; c < c1;) {
        struct grid_hist *cov[SOL_MAX_THREADS];
        int ncov = 0;
        size_t e = c1; /* the run ends where a histogram begins or ends */
        for (int u = 0; u < nth; u++) {
            struct grid_hist *U = &g->hist[u];
            if (U->lo > U->hi || U->hi < c) continue;
            if (U->lo > c) {
                e = U->lo < e ? U->lo : e;
                continue;
            }
            cov[ncov++] = U;
            e = U->hi + 1 < e ? U->hi + 1 : e;
        }
        uint32_t *start = g->start;
        if (ncov == 0) {
            for (; c < e; c++) start[c] = off;
        } else if (ncov == 1) {
            off = grid_starts_run(start, cov[0]->h, cov[0]->lo, c, e, off);
            c = e;
        } else {
            for (; c < e; c++) {
                start[c] = off;
                for (int k = 0; k < ncov; k++) {
                    uint32_t *h = cov[k]->h + (c - cov[k]->lo), v = *h;
                    *h = off;
                    off += v;
                }
            }
        }
    }
}

/* Stable parallel counting sort over all the cells the particles occupy, in one parallel
 * region: each thread finds the cells of its block of particles and counts them; the cell range
 * is then split among the threads, which turn the counts into each thread's first slot per cell
 * (threads in order, so the sort is stable and the same for any thread count) and the cell
 * starts; each thread finally scatters its own block and moves its moved particles. For any
 * order of the particles (the first sort, after the outflow removed some). Returns 0 or -1 when
 * out of memory; *whole as in grid_move_in_place. */
static int grid_sort_global(solver *s, int nt, double **const *fld, int nf, int *whole) {
    sol_grid *g = &s->grid;
    size_t n = s->ps.n;
    int oom = 0;
#pragma omp parallel num_threads(nt)
    {
        int t = omp_get_thread_num(), nth = omp_get_num_threads();
        size_t i0, i1;
        sol_static_range(n, &i0, &i1);
        grid_cells_of(g, s->dim, s->ps.x, i0, i1);
        struct grid_hist *H = &g->hist[t];
        if (grid_hist_count(g, H, i0, i1) || grid_moved_cap(H, i1 - i0)) {
#pragma omp atomic write
            oom = 1;
        }
#pragma omp barrier
        int ok;
#pragma omp atomic read
        ok = oom;
        ok = !ok;
        size_t lo = g->ncell, hi = 0;
        for (int u = 0; u < nth; u++)
            if (g->hist[u].lo <= g->hist[u].hi) {
                lo = g->hist[u].lo < lo ? g->hist[u].lo : lo;
                hi = g->hist[u].hi > hi ? g->hist[u].hi : hi;
            }
        if (n == 0) lo = hi = 0;
#pragma omp single nowait
        grid_fill_outside(g, lo, hi, n);
        /* this thread's chunk of cells: first the particles it holds (read only), then, with
         * the chunks before it summed, each cell's start and each thread's first slot in the
         * cell (threads in order: the sort is stable), written over the counts */
        size_t len = hi - lo + 1;
        size_t c0 = lo + len * (size_t)t / (size_t)nth, c1 = lo + len * (size_t)(t + 1) / (size_t)nth;
        size_t sum = 0;
        if (ok && nth > 1)
            for (int u = 0; u < nth; u++) {
                const struct grid_hist *U = &g->hist[u];
                size_t a = c0 > U->lo ? c0 : U->lo, b = c1 < U->hi + 1 ? c1 : U->hi + 1;
                for (size_t c = a; c < b; c++) sum += U->h[c - U->lo];
            }
        H->sum = sum;
#pragma omp barrier
        uint32_t off = 0;
        for (int u = 0; u < t; u++) off += (uint32_t)g->hist[u].sum;
        if (ok) grid_starts_chunk(g, nth, c0, c1, off);
#pragma omp barrier
        H->nmv = 0;
        if (ok && H->lo <= H->hi) grid_scatter(g, H, H->h, i0, i1, H->lo, H->hi - H->lo + 1);
        double busy = 0; /* not measured: the global sort is rare */
        grid_move_in_place(s, H, i0, i1 - i0, ok, fld, nf, whole, &busy);
    }
    return oom ? -1 : 0;
}

/* the cell of particle i in the last sort (the first c with start[c + 1] > i) */
static size_t grid_old_cell(const sol_grid *g, size_t i) {
    size_t lo = 0, hi = g->ncell;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (g->start[mid + 1] > i) hi = mid;
        else lo = mid + 1;
    }
    return lo;
}

/* The sort of a state still in the last sort's order (the same n), with no data shared between
 * the threads but one count each: thread t owns the cells C[t] .. C[t + 1] - 1 that held its
 * share of the particles last step (its block of the streaming loops' cut, sol_stream_cut). A
 * particle moves less than a cell per step (CFL), so its cell index changes by at most
 * M = 1 + nx (+ nx ny in 3D); thread t scans the particles of its cells and of M cells either
 * side, and counts, places and moves those now in its own cells, in its own histogram, cell
 * starts and slots. The slots are those of the global sort. Returns
 * 1 when done, 0 when the counts do not add up to n (a particle moved further, or wrapped a
 * periodic y or z edge: the global sort must run), -1 when out of memory; *whole as in
 * grid_move_in_place. */
static int grid_sort_local(solver *s, int nt, double **const *fld, int nf, int *whole) {
    sol_grid *g = &s->grid;
    size_t n = s->ps.n, nc = g->ncell;
    size_t M = 1 + (size_t)g->n[0] + (s->dim == 3 ? (size_t)g->n[0] * (size_t)g->n[1] : 0);
    const double *cut = sol_stream_cut(s, nt);
    if (!cut) return -1;
    size_t C[SOL_MAX_THREADS + 1];
    C[0] = 0;
    C[nt] = nc;
    for (int t = 1; t < nt; t++) C[t] = grid_old_cell(g, sol_cut_bound(cut, nt, n, t));
    /* every cell a particle can reach: the last active range and M either side */
    size_t wlo = g->act_lo > M ? g->act_lo - M : 0;
    size_t whi = g->act_hi + M + 1 < nc ? g->act_hi + M + 1 : nc;
    int oom = 0, split = 1;
    size_t counted = 0;
#pragma omp parallel num_threads(nt)
    {
        int t = omp_get_thread_num();
        struct grid_hist *H = &g->hist[t];
        if (omp_get_num_threads() != nt) { /* the cells were split for nt threads */
#pragma omp atomic write
            split = 0;
        } else {
            size_t L = C[t] > wlo ? C[t] : wlo, U = C[t + 1] < whi ? C[t + 1] : whi;
            U = U > L ? U : L;
            /* the old starts are read before any thread writes new ones (first barrier) */
            size_t s0 = g->start[C[t] > M ? C[t] - M : 0];
            size_t s1 = g->start[C[t + 1] + M < nc ? C[t + 1] + M : nc];
            double w0 = omp_get_wtime(), busy;
            grid_cells_of(g, s->dim, s->ps.x, g->start[C[t]], g->start[C[t + 1]]);
            if (grid_hist_room(H, U - L) || grid_moved_cap(H, s1 - s0)) {
#pragma omp atomic write
                oom = 1;
            }
            busy = omp_get_wtime() - w0;
#pragma omp barrier
            int ok;
#pragma omp atomic read
            ok = oom;
            ok = !ok;
            size_t cnt = 0, clo = nc, chi = 0;
            w0 = omp_get_wtime();
            if (ok) {
                memset(H->h, 0, (U - L) * sizeof(uint32_t));
                cnt = grid_count_runs(g, H->h, s0, s1, L, U - L, &clo, &chi);
            }
            busy += omp_get_wtime() - w0;
            H->sum = cnt;
            H->lo = clo;
            H->hi = chi;
#pragma omp atomic
            counted += cnt;
#pragma omp barrier
            size_t all;
#pragma omp atomic read
            all = counted;
            if (ok && all == n) { /* the same for every thread */
                size_t off = 0, lo = nc, hi = 0;
                for (int u = 0; u < nt; u++) {
                    const struct grid_hist *V = &g->hist[u];
                    if (u < t) off += V->sum;
                    if (V->lo <= V->hi) {
                        lo = V->lo < lo ? V->lo : lo;
                        hi = V->hi > hi ? V->hi : hi;
                    }
                }
#pragma omp single nowait
                grid_fill_outside(g, lo, hi, n);
                /* the starts of this thread's cells in the active range, over the counts */
                w0 = omp_get_wtime();
                size_t a = L > lo ? L : lo, b = U < hi + 1 ? U : hi + 1;
                grid_starts_run(g->start, H->h, L, a, b, (uint32_t)off);
                H->nmv = 0;
                grid_scatter(g, H, H->h, s0, s1, L, U - L);
                busy += omp_get_wtime() - w0;
                grid_move_in_place(s, H, off, cnt, 1, fld, nf, whole, &busy);
                sol_stream_add(s, busy, cnt);
            }
        }
    }
    if (oom) return -1;
    return split && counted == n;
}

/* Sorts the particles by cell (stable: within a cell they keep their order), fills the cell
 * starts and moves every per-particle array along: the local sort when the particles are in
 * the last sort's order, else (or when it fails) the global one. Returns 0 or -1 when out of
 * memory (after log_error). */
int grid_sort(solver *s) {
    sol_grid *g = &s->grid;
    part_set *ps = &s->ps;
    size_t n = ps->n;
    if (!g->cell_of || !g->perm) {
        g->cell_of = realloc(g->cell_of, (ps->cap + 1) * sizeof(uint32_t));
        g->perm = realloc(g->perm, (ps->cap + 1) * sizeof(uint32_t));
        if (!g->cell_of || !g->perm) {
            log_error("out of memory sorting %zu particles", n);
            return -1;
        }
    }
    int nt = sol_threads();
    if (nt > g->nhist) {
        struct grid_hist *hs = realloc(g->hist, (size_t)nt * sizeof *hs);
        if (!hs) {
            log_error("out of memory sorting %zu particles", n);
            return -1;
        }
        memset(hs + g->nhist, 0, (size_t)(nt - g->nhist) * sizeof *hs);
        g->hist = hs;
        g->nhist = nt;
    }
    double **fld[GRID_FIELDS_MAX];
    int nf = grid_fields(s, fld);
    if (grid_spares(s, n)) {
        log_error("out of memory sorting %zu particles", n);
        return -1;
    }
    int whole = 0, rc = n > 0 && g->act_n == n ? grid_sort_local(s, nt, fld, nf, &whole) : 0;
    if (rc == 0) {
        whole = 0;
        g->global_sorts++;
        rc = grid_sort_global(s, nt, fld, nf, &whole);
    }
    if (rc < 0) {
        log_error("out of memory sorting %zu particles", n);
        return -1;
    }
    if (whole) grid_permute_all(s, g->perm, n, fld, nf);
    return 0;
}

/* the cells that have faces into g->fcell, ascending; 0 or -1 when out of memory */
static int grid_list_face_cells(sol_grid *g) {
    size_t m = 0;
    for (size_t c = 0; c < g->ncell; c++) m += g->fstart[c + 1] > g->fstart[c];
    free(g->fcell);
    g->fcell = malloc((m + 1) * sizeof(uint32_t));
    if (!g->fcell) {
        log_error("out of memory listing the %zu cells that have faces", m);
        return -1;
    }
    g->nfcell = 0;
    for (size_t c = 0; c < g->ncell; c++)
        if (g->fstart[c + 1] > g->fstart[c]) g->fcell[g->nfcell++] = (uint32_t)c;
    return 0;
}

/* Faces are binned into every cell that their bounding box, grown by R, overlaps: a particle
 * in a cell then finds every face within R among its cell's faces. Returns 0, or -1 when out of
 * memory or past the 32-bit count of the bins. */
int grid_bin_faces(solver *s) {
    sol_grid *g = &s->grid;
    const bnd_set *b = &s->bnd;
    int lo[3], hi[3];
    uint32_t *cursor = NULL;
    memset(g->fstart, 0, (g->ncell + 1) * sizeof(uint32_t));
    for (int pass = 0; pass < 2; pass++) {
        if (pass == 1) {
            size_t acc = 0;
            for (size_t c = 0; c <= g->ncell; c++) {
                size_t k = g->fstart[c];
                g->fstart[c] = (uint32_t)acc;
                acc += k;
                if (acc >= UINT32_MAX) {
                    log_error("%s: more than 2^32 cell-face pairs: the cells are too small for "
                              "the %zu faces", s->case_path, b->nf);
                    return -1;
                }
            }
            free(g->fidx);
            g->fidx = malloc((acc + 1) * sizeof(int32_t));
            cursor = malloc((g->ncell + 1) * sizeof(uint32_t));
            if (!g->fidx || !cursor) {
                free(cursor);
                log_error("out of memory binning %zu faces", b->nf);
                return -1;
            }
            memcpy(cursor, g->fstart, (g->ncell + 1) * sizeof(uint32_t));
        }
        for (size_t f = 0; f < b->nf; f++) {
            double flo[3] = {INFINITY, INFINITY, INFINITY}, fhi[3] = {-INFINITY, -INFINITY, -INFINITY};
            for (int j = 0; j < 4 && b->face[4 * f + j] >= 0; j++)
                for (int a = 0; a < s->dim; a++) {
                    double x = b->vert[3 * b->face[4 * f + j] + a];
                    flo[a] = fmin(flo[a], x);
                    fhi[a] = fmax(fhi[a], x);
                }
            int skip = 0;
            for (int a = 0; a < 3; a++) {
                if (a >= s->dim) {
                    lo[a] = hi[a] = 0;
                    continue;
                }
                if (fhi[a] + s->R < g->lo[a] || flo[a] - s->R > g->hi[a]) skip = 1;
                lo[a] = grid_axis_index(g, a, flo[a] - s->R);
                hi[a] = grid_axis_index(g, a, fhi[a] + s->R);
            }
            if (skip) continue;
            for (int k = lo[2]; k <= hi[2]; k++)
                for (int j = lo[1]; j <= hi[1]; j++)
                    for (int i = lo[0]; i <= hi[0]; i++) {
                        size_t c = ((size_t)k * g->n[1] + j) * g->n[0] + i;
                        if (pass == 0) g->fstart[c]++;
                        else g->fidx[cursor[c]++] = (int32_t)f;
                    }
        }
    }
    free(cursor);
    return grid_list_face_cells(g);
}
