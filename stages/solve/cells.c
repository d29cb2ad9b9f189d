/* Background grid: cells of side >= R = 2h over the domain box, the sort of the particles by
 * cell every step (a local one that moves the fewest particles, a stable counting sort when
 * the particles are in no cell order), and the faces each cell can see. */
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "log.h"
#include "simd.h"
#include "solver.h"

/* domain box: the case's [domain] box, or the walls' and particles' bounding box with a margin
 * of 2R, and three times its height above it (room for run-up jets: the Lobovsky impact throws
 * water more than twice the tank height); periodic axes are exactly their period. */
static void cells_domain(solver *s, double lo[3], double hi[3]) {
    const case_t *c = &s->cs;
    int dim = s->par.dim;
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
    double height = hi[s->par.vert] - lo[s->par.vert];
    for (int a = 0; a < dim; a++) {
        lo[a] -= 2 * s->par.R;
        hi[a] += 2 * s->par.R;
    }
    hi[s->par.vert] += 3 * height;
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

#define CELLS_BYTES_PER_CELL 16.0 /* the sort's and the face bins' starts, the marks, at least */

/* Refuses a cell grid the ids cannot number or this machine cannot hold in half its memory
 * (a boundary face far from the water, say a DEM cell of 1e6 m, stretches the domain box),
 * naming the box and the cause. 0, or -1 after log_error. */
static int cells_check_size(const solver *s, const cells_grid *g) {
    double n = (double)g->n[0] * g->n[1] * g->n[2], need = n * CELLS_BYTES_PER_CELL;
    double phys = (double)sysconf(_SC_PHYS_PAGES) * (double)sysconf(_SC_PAGESIZE);
    if (n <= 2e9 && !(phys > 0 && need > 0.5 * phys)) return 0;
    log_error("%s: the domain box [%.4g, %.4g] x [%.4g, %.4g] x [%.4g, %.4g] m (the particles and "
              "every boundary face) makes %.3g cells of the kernel radius %.4g m, about %.3g GB, "
              "more than %s: a face far from the water, or a dx far too small",
              s->case_path, g->lo[0], g->hi[0], g->lo[1], g->hi[1], g->lo[2], g->hi[2], n,
              s->par.R, need / 1e9, n > 2e9 ? "the grid can number" : "half this machine's memory");
    return -1;
}

int cells_setup(solver *s) {
    cells_grid *g = &s->grid;
    memset(g, 0, sizeof *g);
    g->dim = s->par.dim;
    cells_domain(s, g->lo, g->hi);
    g->ncell = 1;
    for (int a = 0; a < 3; a++) {
        g->periodic[a] = a < s->par.dim && s->cs.periodic[a];
        if (g->periodic[a]) g->any_periodic = 1;
        if (a >= s->par.dim) {
            g->n[a] = 1;
            g->cs[a] = g->inv_cs[a] = 1;
            continue;
        }
        double L = g->hi[a] - g->lo[a];
        double q = floor(L / s->par.R);
        g->n[a] = q > 2e9 ? 2000000000 : (int)q; /* cells_check_size refuses it */
        if (g->n[a] < 1) g->n[a] = 1;
        if (g->periodic[a] && g->n[a] < 3) {
            log_error("%s: periodic axis %c: period %.6g m is shorter than 3 kernel radii (%.6g m)",
                      s->case_path, 'x' + a, L, 3 * s->par.R);
            return -1;
        }
        g->cs[a] = L / g->n[a];
        g->inv_cs[a] = g->n[a] / L;
        g->ncell *= (size_t)g->n[a];
    }
    if (cells_check_size(s, g)) return -1;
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

void cells_free(cells_grid *g) {
    free(g->start);
    free(g->cell_of);
    free(g->perm);
    free(g->fstart);
    free(g->fidx);
    free(g->fcell);
    for (int t = 0; t < g->nhist; t++) {
        free(g->hist[t].h);
        free(g->hist[t].mv);
        free(g->hist[t].src);
        free(g->hist[t].chg);
        free(g->hist[t].arr);
        free(g->hist[t].buf);
        free(g->hist[t].rec);
    }
    free(g->hist);
    memset(g, 0, sizeof *g);
}

/* The per-particle double arrays the sort must carry along (the state, and the arrays modules
 * registered in s->carry while they are live), into fld; returns their count. */
enum { CELLS_FIELDS_MAX = 12 + SOL_CARRY_MAX };
static int cells_fields(solver *s, double **fld[CELLS_FIELDS_MAX]) {
    part_set *ps = &s->ps;
    int nf = 0;
    for (int a = 0; a < s->par.dim; a++) {
        fld[nf++] = &ps->x[a];
        fld[nf++] = &ps->v[a];
    }
    fld[nf++] = &ps->rho;
    fld[nf++] = &ps->p;
    fld[nf++] = &ps->mass;
    if (s->carry.live)
        for (int k = 0; k < s->carry.n; k++) fld[nf++] = s->carry.arr[k];
    return nf;
}

/* Room for need entries in the buffer *buf of *cap (grown by a quarter and kept: the sort's
 * per-thread sizes drift slowly); 0 or -1 when out of memory. */
static int cells_u32_room(uint32_t **buf, size_t *cap, size_t need) {
    if (need <= *cap) return 0;
    uint32_t *b = realloc(*buf, (need + need / 4 + 16) * sizeof(uint32_t));
    if (!b) return -1;
    *buf = b;
    *cap = need + need / 4 + 16;
    return 0;
}

/* Room in H's lists of moved slots and their sources for a block of m particles; 0 or -1. */
static int cells_moved_cap(struct cells_hist *H, size_t m) {
    if (m <= H->mvcap) return 0;
    size_t cap = m + m / 4 + 16;
    uint32_t *a = realloc(H->mv, cap * sizeof *a);
    if (a) H->mv = a;
    uint32_t *b = a ? realloc(H->src, cap * sizeof *b) : NULL;
    if (b) H->src = b;
    if (!a || !b) return -1;
    H->mvcap = cap;
    return 0;
}

/* Room in H's list of changes for a block of m particles; 0 or -1. */
static int cells_change_room(struct cells_hist *H, size_t m) {
    if (m <= H->chgcap) return 0;
    size_t cap = m + m / 4 + 16;
    struct cells_change *c = realloc(H->chg, cap * sizeof *c);
    if (!c) return -1;
    H->chg = c;
    H->chgcap = cap;
    return 0;
}

/* The spare arrays, as long as the arrays they swap with (ps->cap: the sort keeps it); 0 or
 * -1 when out of memory. */
static int cells_spares(solver *s, size_t n) {
    size_t cap = s->ps.cap > n ? s->ps.cap : n;
    for (int k = 0; k < SOL_SPARES; k++)
        if (!s->alt_f64[k] && !(s->alt_f64[k] = malloc((cap + 1) * sizeof(double)))) return -1;
    if ((!s->alt_id && !(s->alt_id = malloc((cap + 1) * sizeof(int32_t)))) ||
        (!s->alt_kind && !(s->alt_kind = malloc(cap + 1))))
        return -1;
    return 0;
}

/* whether the nf fields of H's moved particles fit in its block's part of the spares, len
 * slots: SOL_SPARES fields side by side and the rest in rows after them */
static inline int cells_moves_fit_spares(const struct cells_hist *H, size_t len, int nf) {
    return H->nmv * (size_t)((nf + SOL_SPARES - 1) / SOL_SPARES) <= len;
}

/* Room for H's moved particles' nf fields where its part of the spares (len slots) is too
 * small: its own buffer (the local sort, which never permutes whole arrays); 0 or -1 when out
 * of memory. */
static int cells_moved_room(struct cells_hist *H, size_t len, int nf) {
    size_t need = H->nmv * (size_t)nf;
    if (cells_moves_fit_spares(H, len, nf) || need <= H->bufcap) return 0;
    double *b = realloc(H->buf, (need + need / 4 + 16) * sizeof *b);
    if (!b) return -1;
    H->buf = b;
    H->bufcap = need + need / 4 + 16;
    return 0;
}

/* Where thread H (block i0 .. i0 + len - 1) keeps field f of its m moved particles: in its
 * block's part of the spares when they fit there (cells_moves_fit_spares), else in H->buf
 * (cells_moved_room). */
static inline double *cells_moved_slot(solver *s, const struct cells_hist *H, size_t i0,
                                      size_t len, int nf, int f) {
    size_t m = H->nmv;
    if (!cells_moves_fit_spares(H, len, nf)) return H->buf + (size_t)f * m;
    return s->alt_f64[f % SOL_SPARES] + i0 + (size_t)(f / SOL_SPARES) * m;
}

/* The moved particles' state, gathered from their old slots H->src[k] into the scratch; nothing
 * is written in place, so every thread gathers before any puts back. src[k] then holds the
 * cell of the particle that slot mv[k] takes, for cells_moved_put to keep cell_of in slot
 * order. */
static void cells_moved_gather(solver *s, const struct cells_hist *H, size_t i0, size_t len,
                              double **const *fld, int nf) {
    uint32_t *src = H->src;
    size_t m = H->nmv;
    for (int f = 0; f < nf; f++) {
        const double *S = *fld[f];
        double *D = cells_moved_slot(s, H, i0, len, nf, f);
        for (size_t k = 0; k < m; k++) D[k] = S[src[k]];
    }
    int32_t *vid = s->alt_id + i0;
    uint8_t *vkind = s->alt_kind + i0;
    for (size_t k = 0; k < m; k++) {
        vid[k] = s->ps.id[src[k]];
        vkind[k] = s->ps.kind[src[k]];
        src[k] = s->grid.cell_of[src[k]];
    }
}

/* ... and written to their new slots (after every thread's gather) */
static void cells_moved_put(solver *s, const struct cells_hist *H, size_t i0, size_t len,
                           double **const *fld, int nf) {
    const uint32_t *mv = H->mv;
    size_t m = H->nmv;
    for (int f = 0; f < nf; f++) {
        double *D = *fld[f];
        const double *S = cells_moved_slot(s, H, i0, len, nf, f);
        for (size_t k = 0; k < m; k++) D[mv[k]] = S[k];
    }
    const int32_t *vid = s->alt_id + i0;
    const uint8_t *vkind = s->alt_kind + i0;
    for (size_t k = 0; k < m; k++) {
        s->ps.id[mv[k]] = vid[k];
        s->ps.kind[mv[k]] = vkind[k];
        s->grid.cell_of[mv[k]] = H->src[k];
    }
}

/* Gathers every per-particle state array into the sorted order, one array at a time into one
 * of SOL_SPARES spare buffers; the gathered array swaps with the spare, which then holds the
 * old order of that array and becomes the spare of a later field. The gathers of SOL_SPARES
 * fields in a row are independent, so they run without a barrier between them; a barrier
 * comes only before a spare is reused (after every SOL_SPARES fields: each thread must have
 * read the old array first). 8 bytes per particle per spare (and 5 for id and kind) of
 * scratch rather than a second copy of the whole state (cells_sort has made sure of the spares
 * and listed the fields fld[0 .. nf)). All of it runs in one parallel region
 * with the same static partition as the other particle loops (each thread's particles land
 * in its own core's cache). */
static void cells_permute_all(solver *s, const uint32_t *perm, size_t n, double **const *fld,
                             int nf) {
    part_set *ps = &s->ps;
    /* field f is gathered from src[f] into dst[f]; the array it leaves is the spare of field
     * f + SOL_SPARES */
    const double *src[CELLS_FIELDS_MAX];
    double *dst[CELLS_FIELDS_MAX];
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
        balance_static_range(n, &i0, &i1);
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
static void cells_fill_outside(cells_grid *g, size_t lo, size_t hi, size_t n) {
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

/* out[i] = cells_cell_of(i) for the particles i0 .. i1 - 1 (one loop per dimension: no branch
 * in the loop); with check, returns 1 when a cell index differs by more than M from old[i]
 * (the particle's cell in the last sort), else 0 */
static inline __attribute__((always_inline)) int cells_cells_loop(cells_grid *g, int dim,
                                                                 double *const x[3], size_t i0,
                                                                 size_t i1, uint32_t *out,
                                                                 const uint32_t *old,
                                                                 const int check, uint32_t M) {
    const double *x0 = x[0], *x1 = x[1], *x2 = x[dim == 3 ? 2 : 1];
    const double l0 = g->lo[0], l1 = g->lo[1], l2 = g->lo[2];
    const double s0 = g->inv_cs[0], s1 = g->inv_cs[1], s2 = g->inv_cs[2];
    const double n0 = g->n[0], n1 = g->n[1], n2 = g->n[2];
    const uint32_t nx = (uint32_t)g->n[0], nxy = dim == 3 ? nx * (uint32_t)g->n[1] : 0;
    uint32_t far = 0;
#pragma omp simd reduction(| : far)
    for (size_t i = i0; i < i1; i++) {
        uint32_t c = (uint32_t)cells_index_clamp((x2[i] - l2) * s2, n2) * nxy +
                     (uint32_t)cells_index_clamp((x1[i] - l1) * s1, n1) * nx +
                     (uint32_t)cells_index_clamp((x0[i] - l0) * s0, n0);
        if (check) far |= (c > old[i] + M) | (old[i] > c + M);
        out[i] = c;
    }
    return far != 0;
}

/* cell_of[i] = cells_cell_of(i) for the particles i0 .. i1 - 1 */
SPATE_HOT static void cells_cells_of(cells_grid *g, int dim, double *const x[3], size_t i0,
                                    size_t i1) {
    cells_cells_loop(g, dim, x, i0, i1, g->cell_of, NULL, 0, 0);
}

/* The local sort's first pass, over the old slots i0 .. i1 - 1 of one thread: each particle's
 * new cell into cell_of, and those whose cell changed (from their last sort's cell in old)
 * listed in H->chg, in slot order, so by old cell too (grown as needed: a few per cent change
 * cell per step). Returns 1 when one moved further than M cells in index, else 0: the local
 * sort cannot place it on every thread count, so the global sort runs, on any thread count,
 * for the same order; -1 when out of memory. */
SPATE_HOT static int cells_cells_changed(cells_grid *g, int dim, double *const x[3], size_t i0,
                                        size_t i1, const uint32_t *restrict old, uint32_t M,
                                        struct cells_hist *H) {
    const uint32_t *restrict nw = g->cell_of;
    int far = cells_cells_loop(g, dim, x, i0, i1, g->cell_of, old, 1, M);
    size_t k = 0;
    for (size_t i = i0; i < i1; i++) /* a branch: faster here than a store every time */
        if (nw[i] != old[i]) {
            if (k == H->chgcap && cells_change_room(H, k + 1)) return -1;
            H->chg[k++] = (struct cells_change){(uint32_t)i, old[i], nw[i]};
        }
    H->nchg = k;
    return far;
}

/* After a sort that permuted whole arrays: cell_of[i] = the cell of slot i, from the starts
 * (after a sort, cell_of always holds each slot's cell: cells_cells_changed compares). */
static void cells_cells_from_starts(cells_grid *g) {
    for (size_t c = g->act_lo; c <= g->act_hi && c < g->ncell; c++)
        for (size_t j = g->start[c]; j < g->start[c + 1]; j++) g->cell_of[j] = (uint32_t)c;
}

/* Room in H's histogram for len cells; 0 or -1. */
static int cells_hist_room(struct cells_hist *H, size_t len) { return cells_u32_room(&H->h, &H->cap, len); }

/* The end of the run of particles from i (before i1) that share cell[i]: the particles are still
 * in the last step's cell order, so both sorts' passes go one run of one cell at a time. */
static inline size_t cells_run_end(const uint32_t *cell, size_t i, size_t i1) {
    size_t j = i + 1;
    while (j < i1 && cell[j] == cell[i]) j++;
    return j;
}

/* Counts the particles i0 .. i1 - 1 (cells in cell_of) whose cell is one of lo .. lo + len - 1
 * into h[c - lo], a run of one cell at a time (the particles are still in the last step's cell
 * order); returns how many it counted, and the lowest and highest of their cells in *clo, *chi
 * (left as they are when none). */
static size_t cells_count_runs(const cells_grid *g, uint32_t *h, size_t i0, size_t i1, size_t lo,
                              size_t len, size_t *clo, size_t *chi) {
    const uint32_t *cell = g->cell_of;
    size_t cnt = 0;
    for (size_t i = i0; i < i1;) {
        uint32_t c = cell[i];
        size_t j = cells_run_end(cell, i, i1);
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
static int cells_hist_count(cells_grid *g, struct cells_hist *H, size_t i0, size_t i1) {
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
    if (cells_hist_room(H, len)) return -1;
    memset(H->h, 0, len * sizeof(uint32_t));
    cells_count_runs(g, H->h, i0, i1, lo, len, &clo, &chi);
    return 0;
}

/* Slots for the particles i0 .. i1 - 1 whose cell is one of lo .. lo + len - 1, from the
 * cursors h[c - lo] (each cell's next slot), into perm, a run of one cell at a time; the slots
 * whose particle changes are listed in H->mv, and where it comes from in H->src
 * (cells_moves_apply). */
static void cells_scatter(cells_grid *g, struct cells_hist *H, uint32_t *h, size_t i0, size_t i1,
                         size_t lo, size_t len) {
    const uint32_t *cell = g->cell_of;
    uint32_t *perm = g->perm, *mv = H->mv, *src = H->src;
    size_t k = 0;
    for (size_t i = i0; i < i1;) {
        uint32_t c = cell[i];
        size_t j = cells_run_end(cell, i, i1);
        if ((size_t)c - lo < len) {
            uint32_t dst = h[c - lo];
            for (; i < j; i++, dst++) {
                perm[dst] = (uint32_t)i;
                mv[k] = dst;
                src[k] = (uint32_t)i;
                k += dst != i;
            }
            h[c - lo] = dst;
        }
        i = j;
    }
    H->nmv = k;
}

/* The local sort's scratch of one thread over the cells L .. L + len - 1 of its window, in
 * chunks of CELLS_CHUNK cells. Most cells are empty, or untouched by any particle that changed
 * cell and not shifted: a chunk of those is passed over whole, and only the others get a
 * record (the scratch takes a few bytes per particle, not 12 per cell of the window). */
enum { CELLS_CHUNK = 16 };
struct cells_chunk {
    uint32_t os[CELLS_CHUNK + 1]; /* the old starts of its cells, and of the cell after them */
    uint32_t ar[CELLS_CHUNK];     /* the count of particles arriving in each cell, then the
                                    first of its arrivals in H->arr */
    uint32_t cur[CELLS_CHUNK];    /* the net change of each cell's count, then the end of its
                                    arrivals in H->arr */
};
typedef struct {
    uint32_t *rec_of; /* per chunk: 0, or 1 + the index of its record in H->rec */
    size_t nch;
    uint32_t next; /* the old start of cell L + len (the next thread's first) */
} cells_window;

/* chunk k's record in H, made (cleared) when it has none; NULL when out of memory. A pointer
 * into H->rec holds only until the next record is made. */
static struct cells_chunk *cells_chunk_rec(struct cells_hist *H, cells_window *w, size_t k) {
    if (w->rec_of[k]) return &H->rec[w->rec_of[k] - 1];
    if (H->nrec == H->reccap) {
        size_t cap = H->reccap + H->reccap / 4 + 16;
        struct cells_chunk *r = realloc(H->rec, cap * sizeof *r);
        if (!r) return NULL;
        H->rec = r;
        H->reccap = cap;
    }
    struct cells_chunk *r = &H->rec[H->nrec++];
    memset(r, 0, sizeof *r);
    w->rec_of[k] = (uint32_t)H->nrec;
    return r;
}

/* The local sort's new cell starts for the cells L .. U - 1 of one thread, from their old
 * starts (in g->start, and the next thread's first in w->next) and every thread's changes (the
 * nt lists H->chg): a cell's count is its old one, plus the particles that came, less those
 * that left, so its start is the old one plus F, the particles that crossed its lower edge
 * downwards less those that crossed it upwards. F only changes in the chunks some change
 * touched. Writes start[c] for c in L .. U - 1 and returns the slot after them, or -1 when
 * out of memory. The chunks to be placed get a record with their old starts; the slots of the
 * particles arriving in their cells are listed by cell, in slot order, in H->arr. H->lo, H->hi
 * become the lowest and highest of the cells that now hold particles (hi < lo: none). */
static long cells_starts_changed(cells_grid *g, struct cells_hist *H, int nt, size_t L, size_t U,
                                cells_window *w) {
    size_t len = U - L, narr = 0;
    memset(w->rec_of, 0, w->nch * sizeof *w->rec_of);
    H->nrec = 0;
    long F = 0; /* at first for cell L: the crossings of its lower edge */
    for (int u = 0; u < nt; u++) {
        const struct cells_change *chg = g->hist[u].chg;
        for (size_t k = 0, m = g->hist[u].nchg; k < m; k++) {
            size_t f = chg[k].from, to = chg[k].to;
            F += (f >= L && to < L) - (f < L && to >= L);
            struct cells_chunk *r;
            if (to - L < len) {
                if (!(r = cells_chunk_rec(H, w, (to - L) / CELLS_CHUNK))) return -1;
                r->ar[(to - L) % CELLS_CHUNK]++;
                r->cur[(to - L) % CELLS_CHUNK]++;
                narr++;
            }
            if (f - L < len) {
                if (!(r = cells_chunk_rec(H, w, (f - L) / CELLS_CHUNK))) return -1;
                r->cur[(f - L) % CELLS_CHUNK]--;
            }
        }
    }
    if (cells_u32_room(&H->arr, &H->arrcap, narr)) return -1;
    uint32_t *start = g->start + L, aoff = 0;
    for (size_t k = 0; k < w->nch; k++) {
        size_t c0 = k * CELLS_CHUNK, c1 = c0 + CELLS_CHUNK < len ? c0 + CELLS_CHUNK : len;
        uint32_t oe = c1 < len ? start[c1] : w->next; /* not yet rewritten */
        if (!w->rec_of[k] && (F == 0 || oe == start[c0])) { /* unshifted, or empty: no record */
            for (size_t c = c0; F != 0 && c < c1; c++) start[c] = (uint32_t)((long)start[c] + F);
            continue;
        }
        struct cells_chunk *r = cells_chunk_rec(H, w, k);
        if (!r) return -1;
        memcpy(r->os, start + c0, (c1 - c0) * sizeof *r->os);
        r->os[c1 - c0] = oe;
        for (size_t c = c0; c < c1; c++) {
            start[c] = (uint32_t)((long)r->os[c - c0] + F);
            F += (int32_t)r->cur[c - c0];
            uint32_t a = r->ar[c - c0];
            r->ar[c - c0] = r->cur[c - c0] = aoff;
            aoff += a;
        }
    }
    size_t end = (size_t)((long)w->next + F);
    for (int u = 0; u < nt; u++) {
        const struct cells_change *chg = g->hist[u].chg;
        for (size_t k = 0, m = g->hist[u].nchg; k < m; k++) {
            size_t to = (size_t)chg[k].to - L;
            if (to >= len) continue;
            struct cells_chunk *r = &H->rec[w->rec_of[to / CELLS_CHUNK] - 1];
            H->arr[r->cur[to % CELLS_CHUNK]++] = chg[k].slot;
        }
    }
    /* the lowest and highest cells now holding particles: a few from the window's ends */
    size_t lo = L, hi = U;
    while (lo < U && (lo + 1 < U ? g->start[lo + 1] : end) == g->start[lo]) lo++;
    while (hi > lo && (hi < U ? g->start[hi] : end) == g->start[hi - 1]) hi--;
    H->lo = lo < U ? lo : SIZE_MAX;
    H->hi = lo < U ? hi - 1 : 0;
    return (long)end;
}

/* The local sort's slots for the cells L .. U - 1 of one thread (their new starts in
 * g->start, the last one ending at slot end; the chunks with records as cells_starts_changed
 * left them, the others keep every slot). A particle whose old slot lies among its cell's new
 * slots keeps it; the slots whose particle left (into H->mv, ascending) go to the cell's
 * other particles, in the order of their old slots (into H->src). A stable sort shifts every
 * particle between a mover's old slot and its new one (half the particles of the 2D dam break
 * each step, late in the run); here a mover hands on about one slot per cell it passes, and
 * only the slots at the ends of a cell's old and new ranges, and those of the particles that
 * changed cell, are looked at. The order depends on the old order and the cells alone, not on
 * the threads. Returns 0, or -1 when a cell's slots and particles do not match (not expected:
 * the global sort runs instead). */
static int cells_place_changed(cells_grid *g, struct cells_hist *H, size_t L, size_t U, size_t end,
                              const cells_window *w) {
    const uint32_t *cell = g->cell_of, *start = g->start, *arr = H->arr;
    const struct cells_change *dep = H->chg; /* this block's changes: the cells' departures */
    uint32_t *mv = H->mv, *src = H->src;
    size_t nd = H->nchg, d = 0, k = 0, m = 0;
    for (size_t ch = 0; ch < w->nch; ch++) {
        if (!w->rec_of[ch]) continue; /* every particle keeps its slot */
        const struct cells_chunk *r = &H->rec[w->rec_of[ch] - 1];
        size_t c0 = L + ch * CELLS_CHUNK, c1 = c0 + CELLS_CHUNK < U ? c0 + CELLS_CHUNK : U;
        for (size_t c = c0; c < c1; c++) {
            size_t ns = start[c], ne = c + 1 < U ? start[c + 1] : end;
            if (ns == ne) continue; /* empty now (its particles, if any, all left) */
            size_t o0 = r->os[c - c0], o1 = r->os[c - c0 + 1];
            size_t q = r->ar[c - c0], q1 = r->cur[c - c0];
            while (d < nd && dep[d].from < c) d++;
            /* the slots given up, in order: below the old range, in it, above it */
            for (size_t j = ns, j1 = ne < o0 ? ne : o0; j < j1; j++)
                if (cell[j] != c) mv[k++] = (uint32_t)j;
            size_t v0 = ns > o0 ? ns : o0, v1 = ne < o1 ? ne : o1;
            for (size_t e = d; e < nd && dep[e].from == c; e++)
                if (dep[e].slot >= v0 && dep[e].slot < v1) mv[k++] = dep[e].slot;
            for (size_t j = ns > o1 ? ns : o1; j < ne; j++)
                if (cell[j] != c) mv[k++] = (uint32_t)j;
            /* the particles that take them, by old slot: arrivals from below the old range,
             * the cell's own particles below and above its new range, arrivals from above */
            for (; q < q1 && arr[q] < o0; q++)
                if (arr[q] < ns || arr[q] >= ne) src[m++] = arr[q];
            for (size_t j = o0, j1 = o1 < ns ? o1 : ns; j < j1; j++)
                if (cell[j] == c) src[m++] = (uint32_t)j;
            for (size_t j = o0 > ne ? o0 : ne; j < o1; j++)
                if (cell[j] == c) src[m++] = (uint32_t)j;
            for (; q < q1; q++)
                if (arr[q] < ns || arr[q] >= ne) src[m++] = arr[q];
            if (k != m) return -1;
        }
    }
    H->nmv = k;
    return 0;
}

/* The end of both sorts, inside their parallel region: the moved particles of the thread of
 * H (its slots base .. base + len - 1) are gathered into the spares (or H->buf) and, after a
 * barrier (every thread's gather done), put in their new slots, unless *stop was set by then
 * (the state arrays are still as they were: the gathers only read them). The time spent
 * gathering and putting (not waiting) is added to *busy. */
static void cells_moves_apply(solver *s, struct cells_hist *H, size_t base, size_t len,
                             double **const *fld, int nf, int *stop, double *busy) {
    double w0 = omp_get_wtime();
    if (cells_moved_room(H, len, nf)) {
#pragma omp atomic write
        *stop = 1;
    } else {
        cells_moved_gather(s, H, base, len, fld, nf);
    }
    *busy += omp_get_wtime() - w0;
#pragma omp barrier
    int halt;
#pragma omp atomic read
    halt = *stop;
    if (halt) return;
    w0 = omp_get_wtime();
    cells_moved_put(s, H, base, len, fld, nf);
    *busy += omp_get_wtime() - w0;
}

/* Cells c0 .. c1 - 1 counted in one histogram h (of cells lo ..), the first at slot off: each
 * cell's start, and its count turned into its first slot; returns the slot after them. */
static uint32_t cells_starts_run(uint32_t *start, uint32_t *h, size_t lo, size_t c0, size_t c1,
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
static void cells_starts_chunk(cells_grid *g, int nth, size_t c0, size_t c1, uint32_t off) {
    for (size_t c = c0; c < c1;) {
        struct cells_hist *cov[SOL_MAX_THREADS];
        int ncov = 0;
        size_t e = c1; /* the run ends where a histogram begins or ends */
        for (int u = 0; u < nth; u++) {
            struct cells_hist *U = &g->hist[u];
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
            off = cells_starts_run(start, cov[0]->h, cov[0]->lo, c, e, off);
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

/* The lowest and highest of the cells lo .. hi of the first nt threads' sort state (those with
 * hi < lo hold none), into *lo and *hi; ncell and 0 when none does. */
static void cells_hists_range(const cells_grid *g, int nt, size_t *lo, size_t *hi) {
    *lo = g->ncell;
    *hi = 0;
    for (int u = 0; u < nt; u++)
        if (g->hist[u].lo <= g->hist[u].hi) {
            *lo = g->hist[u].lo < *lo ? g->hist[u].lo : *lo;
            *hi = g->hist[u].hi > *hi ? g->hist[u].hi : *hi;
        }
}

/* Stable parallel counting sort over all the cells the particles occupy, in one parallel
 * region: each thread finds the cells of its block of particles and counts them; the cell range
 * is then split among the threads, which turn the counts into each thread's first slot per cell
 * (threads in order, so the sort is stable and the same for any thread count) and the cell
 * starts; each thread finally scatters its own block and moves its moved particles. For any
 * order of the particles (the first sort, after the outflow removed some). Returns 0 or -1 when
 * out of memory; *whole is set when the moved particles did not fit in the spares, and the
 * caller must permute whole arrays (perm). The order of each cell's particles is their old
 * one (the sort is stable). */
static int cells_sort_global(solver *s, int nt, double **const *fld, int nf, int *whole) {
    cells_grid *g = &s->grid;
    size_t n = s->ps.n;
    int oom = 0;
#pragma omp parallel num_threads(nt)
    {
        int t = omp_get_thread_num(), nth = omp_get_num_threads();
        size_t i0, i1;
        balance_static_range(n, &i0, &i1);
        cells_cells_of(g, s->par.dim, s->ps.x, i0, i1);
        struct cells_hist *H = &g->hist[t];
        if (cells_hist_count(g, H, i0, i1) || cells_moved_cap(H, i1 - i0)) {
#pragma omp atomic write
            oom = 1;
        }
#pragma omp barrier
        int ok;
#pragma omp atomic read
        ok = oom;
        ok = !ok;
        size_t lo, hi;
        cells_hists_range(g, nth, &lo, &hi);
        if (n == 0) lo = hi = 0;
#pragma omp single nowait
        cells_fill_outside(g, lo, hi, n);
        /* this thread's chunk of cells: first the particles it holds (read only), then, with
         * the chunks before it summed, each cell's start and each thread's first slot in the
         * cell (threads in order: the sort is stable), written over the counts */
        size_t len = hi - lo + 1;
        size_t c0 = lo + len * (size_t)t / (size_t)nth, c1 = lo + len * (size_t)(t + 1) / (size_t)nth;
        size_t sum = 0;
        if (ok && nth > 1)
            for (int u = 0; u < nth; u++) {
                const struct cells_hist *U = &g->hist[u];
                size_t a = c0 > U->lo ? c0 : U->lo, b = c1 < U->hi + 1 ? c1 : U->hi + 1;
                for (size_t c = a; c < b; c++) sum += U->h[c - U->lo];
            }
        H->sum = sum;
#pragma omp barrier
        uint32_t off = 0;
        for (int u = 0; u < t; u++) off += (uint32_t)g->hist[u].sum;
        if (ok) cells_starts_chunk(g, nth, c0, c1, off);
#pragma omp barrier
        H->nmv = 0;
        if (ok && H->lo <= H->hi) cells_scatter(g, H, H->h, i0, i1, H->lo, H->hi - H->lo + 1);
        double busy = 0; /* not measured: the global sort is rare */
        if (!ok || !cells_moves_fit_spares(H, i1 - i0, nf)) {
#pragma omp atomic write
            *whole = 1; /* the caller permutes whole arrays after the region */
        }
#pragma omp barrier
        int w;
#pragma omp atomic read
        w = *whole;
        if (!w) cells_moves_apply(s, H, i0, i1 - i0, fld, nf, &oom, &busy);
    }
    return oom ? -1 : 0;
}

/* the cell of particle i in the last sort (the first c with start[c + 1] > i) */
static size_t cells_old_cell(const cells_grid *g, size_t i) {
    size_t lo = 0, hi = g->ncell;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (g->start[mid + 1] > i) hi = mid;
        else lo = mid + 1;
    }
    return lo;
}

/* The sort of a state still in the last sort's order (the same n), with no data shared between
 * the threads but their lists of changes: thread t owns the cells C[t] .. C[t + 1] - 1 that
 * held its share of the particles last step (its block of the streaming loops' cut,
 * balance_stream_cut). A particle moves less than a cell per step (CFL), so its cell index changes
 * by at most M = 1 + nx (+ nx ny in 3D). Each thread finds the new cells of its particles and
 * lists those that changed cell (cells_cells_changed); after one barrier, it computes the new
 * starts of its own cells from the old ones and every thread's changes (cells_starts_changed),
 * picks the slots that change hands in its cells (cells_place_changed) and moves their
 * particles (cells_moves_apply: one more barrier). Returns 1 when done, 0 when a particle moved
 * further than M cells (or wrapped a periodic y or z edge), or the moved particles found no
 * room: the global sort must run; -1 when out of memory. */
static int cells_sort_local(solver *s, int nt, double **const *fld, int nf) {
    cells_grid *g = &s->grid;
    size_t n = s->ps.n, nc = g->ncell;
    size_t M = 1 + (size_t)g->n[0] + (s->par.dim == 3 ? (size_t)g->n[0] * (size_t)g->n[1] : 0);
    const double *cut = balance_stream_cut(s, nt);
    if (!cut) return -1;
    size_t C[SOL_MAX_THREADS + 1];
    C[0] = 0;
    C[nt] = nc;
    for (int t = 1; t < nt; t++) C[t] = cells_old_cell(g, balance_cut_bound(cut, nt, n, t));
    /* every cell a particle can reach: the last active range and M either side */
    size_t wlo = g->act_lo > M ? g->act_lo - M : 0;
    size_t whi = g->act_hi + M + 1 < nc ? g->act_hi + M + 1 : nc;
    int oom = 0, split = 1, far = 0, halt = 0; /* halt: nobody puts, the global sort runs */
    uint32_t *old = g->cell_of; /* the last sort's cells, per slot; perm is free till the end */
    g->cell_of = g->perm;
    g->perm = old;
#pragma omp parallel num_threads(nt)
    {
        int t = omp_get_thread_num();
        struct cells_hist *H = &g->hist[t];
        if (omp_get_num_threads() != nt) { /* the cells were split for nt threads */
#pragma omp atomic write
            split = 0;
        } else {
            size_t L = C[t] > wlo ? C[t] : wlo, U = C[t + 1] < whi ? C[t + 1] : whi;
            U = U > L ? U : L;
            size_t i0 = g->start[C[t]], i1 = g->start[C[t + 1]];
            double w0 = omp_get_wtime(), busy;
            size_t nch = (U - L + CELLS_CHUNK - 1) / CELLS_CHUNK;
            int mem = cells_hist_room(H, nch + 1) || cells_change_room(H, (i1 - i0) / 16 + 16);
            cells_window win = {H->h, nch, 0};
            if (mem) {
#pragma omp atomic write
                oom = 1;
            } else { /* the next thread's first start, read before it writes a new one */
                win.next = g->start[U];
                int rc = cells_cells_changed(g, s->par.dim, s->ps.x, i0, i1, old, (uint32_t)M, H);
                if (rc > 0) {
#pragma omp atomic write
                    far = 1;
                } else if (rc < 0) {
#pragma omp atomic write
                    oom = 1;
                }
            }
            busy = omp_get_wtime() - w0;
#pragma omp barrier
            int stop, gone;
#pragma omp atomic read
            stop = oom;
#pragma omp atomic read
            gone = far;
            long end = 0;
            size_t off = 0;
            w0 = omp_get_wtime();
            if (!stop && !gone) { /* the same for every thread */
                end = cells_starts_changed(g, H, nt, L, U, &win);
                off = U > L ? g->start[L] : (size_t)(end > 0 ? end : 0);
                int mem2 = end < 0 || cells_moved_cap(H, (size_t)end - off);
                int odd = !mem2 && cells_place_changed(g, H, L, U, (size_t)end, &win);
                if (mem2 || odd) { /* nothing to gather; nobody puts (after the barrier) */
                    H->nmv = 0;
                    end = (long)off;
#pragma omp atomic write
                    halt = 1;
                    if (mem2) {
#pragma omp atomic write
                        oom = 1;
                    }
                }
                busy += omp_get_wtime() - w0;
                cells_moves_apply(s, H, off, (size_t)end - off, fld, nf, &halt, &busy);
                balance_stream_add(s, busy, (size_t)end - off);
            }
        }
    }
    if (oom) return -1;
    if (!split || far || halt) return 0;
    cells_hists_range(g, nt, &g->act_lo, &g->act_hi);
    return 1;
}

/* Sorts the particles by cell, fills the cell starts and moves every per-particle array along:
 * the local sort when the particles are in the last sort's order (the fewest moves), else (or
 * when it gives up) the global one (stable). Either way the order is the same on any thread
 * count, and cell_of holds each slot's cell afterwards. Returns 0 or -1 when out of memory
 * (after log_error). */
int cells_sort(solver *s) {
    cells_grid *g = &s->grid;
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
    int nt = balance_threads();
    if (nt > g->nhist) {
        struct cells_hist *hs = realloc(g->hist, (size_t)nt * sizeof *hs);
        if (!hs) {
            log_error("out of memory sorting %zu particles", n);
            return -1;
        }
        memset(hs + g->nhist, 0, (size_t)(nt - g->nhist) * sizeof *hs);
        g->hist = hs;
        g->nhist = nt;
    }
    double **fld[CELLS_FIELDS_MAX];
    int nf = cells_fields(s, fld);
    if (cells_spares(s, n)) {
        log_error("out of memory sorting %zu particles", n);
        return -1;
    }
    int whole = 0, rc = n > 0 && g->act_n == n ? cells_sort_local(s, nt, fld, nf) : 0;
    if (rc == 0) {
        g->global_sorts++;
        rc = cells_sort_global(s, nt, fld, nf, &whole);
    }
    if (rc < 0) {
        log_error("out of memory sorting %zu particles", n);
        return -1;
    }
    if (whole) {
        cells_permute_all(s, g->perm, n, fld, nf);
        cells_cells_from_starts(g);
    }
    return 0;
}

/* After a restart: the cells of the last sort, per slot (cell[0 .. n), from the checkpoint),
 * into cell_of, and the cell starts from them, so that the next sort is the local one, as it
 * is in the uninterrupted run (whose order it then continues bit for bit). Returns 0, or -1
 * when the cells do not fit (not ascending, or out of the grid: the global sort runs) or out
 * of memory (after log_error). */
int cells_resume(solver *s, const int32_t *cell, size_t n) {
    cells_grid *g = &s->grid;
    g->act_n = 0; /* till they are in: the global sort */
    if (n != s->ps.n || n == 0) return -1;
    for (size_t i = 0; i < n; i++)
        if (cell[i] < 0 || (size_t)cell[i] >= g->ncell || (i > 0 && cell[i] < cell[i - 1]))
            return -1;
    if (!g->cell_of || !g->perm) {
        g->cell_of = realloc(g->cell_of, (s->ps.cap + 1) * sizeof(uint32_t));
        g->perm = realloc(g->perm, (s->ps.cap + 1) * sizeof(uint32_t));
        if (!g->cell_of || !g->perm) {
            log_error("out of memory resuming the sort of %zu particles", n);
            return -1;
        }
    }
    size_t j = 0;
    for (size_t c = 0; c <= g->ncell; c++) {
        while (j < n && (size_t)cell[j] < c) j++;
        g->start[c] = (uint32_t)j;
    }
    for (size_t i = 0; i < n; i++) g->cell_of[i] = (uint32_t)cell[i];
    g->act_lo = (size_t)cell[0];
    g->act_hi = (size_t)cell[n - 1];
    g->act_n = n;
    return 0;
}

/* the cells that have faces into g->fcell, ascending; 0 or -1 when out of memory */
static int cells_list_face_cells(cells_grid *g) {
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

/* The cell range of face f's bounding box grown by R (solver.h). */
int cells_face_cells(const solver *s, size_t f, int lo[3], int hi[3]) {
    const cells_grid *g = &s->grid;
    const boundary_set *b = &s->bnd;
    double flo[3] = {INFINITY, INFINITY, INFINITY}, fhi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int j = 0; j < 4 && b->face[4 * f + j] >= 0; j++)
        for (int a = 0; a < s->par.dim; a++) {
            double x = b->vert[3 * b->face[4 * f + j] + a];
            flo[a] = fmin(flo[a], x);
            fhi[a] = fmax(fhi[a], x);
        }
    int skip = 0;
    for (int a = 0; a < 3; a++) {
        if (a >= s->par.dim) {
            lo[a] = hi[a] = 0;
            continue;
        }
        if (fhi[a] + s->par.R < g->lo[a] || flo[a] - s->par.R > g->hi[a]) skip = 1;
        lo[a] = cells_axis_index(g, a, flo[a] - s->par.R);
        hi[a] = cells_axis_index(g, a, fhi[a] + s->par.R);
    }
    return !skip;
}

/* Faces are binned into every cell that their bounding box, grown by R, overlaps: a particle
 * in a cell then finds every face within R among its cell's faces. Returns 0, or -1 when out of
 * memory or past the 32-bit count of the bins. */
int cells_bin_faces(solver *s) {
    cells_grid *g = &s->grid;
    const boundary_set *b = &s->bnd;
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
            if (!cells_face_cells(s, f, lo, hi)) continue;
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
    return cells_list_face_cells(g);
}
