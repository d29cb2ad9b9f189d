/* SA-SPH boundary terms per step: every particle whose cell sees a face gets a slot in s->bt,
 * filled by sab_compute (common/sabound.c); particles with no face within R keep bi = -1 and
 * pay nothing for boundaries. */
#include <stdlib.h>

#include "log.h"
#include "solver.h"

static size_t bterms_cell_of(const solver *s, size_t i) {
    const sol_grid *g = &s->grid;
    size_t c = 0;
    for (int a = s->dim - 1; a >= 0; a--) {
        int k = (int)((s->ps.x[a][i] - g->lo[a]) / g->cs[a]);
        if (k < 0) k = 0;
        if (k >= g->n[a]) k = g->n[a] - 1;
        c = c * g->n[a] + k;
    }
    return c;
}

int bterms_update(solver *s) {
    size_t n = s->ps.n, nslot = 0;
    const sol_grid *g = &s->grid;
    if (!s->bnd.nf) {
        for (size_t i = 0; i < n; i++) s->bi[i] = -1;
        s->nbt = 0;
        return 0;
    }
    for (size_t i = 0; i < n; i++) {
        size_t c = bterms_cell_of(s, i);
        s->bi[i] = g->fstart[c + 1] > g->fstart[c] ? (int32_t)nslot++ : -1;
    }
    if (nslot > s->btcap) {
        size_t cap = nslot + nslot / 4 + 16;
        sab_terms *bt = realloc(s->bt, cap * sizeof(sab_terms));
        if (!bt) {
            log_error("out of memory for boundary terms of %zu particles", nslot);
            return -1;
        }
        s->bt = bt;
        s->btcap = cap;
    }
    s->nbt = nslot;
#pragma omp parallel for schedule(dynamic, 64)
    for (size_t i = 0; i < n; i++) {
        if (s->bi[i] < 0) continue;
        size_t c = bterms_cell_of(s, i);
        double x0[3] = {s->ps.x[0][i], s->ps.x[1][i], s->dim == 3 ? s->ps.x[2][i] : 0};
        const int32_t *cand = g->fidx + g->fstart[c];
        int ncand = (int)(g->fstart[c + 1] - g->fstart[c]);
        if (!sab_compute(&s->sab, x0, cand, ncand, &s->bt[s->bi[i]])) s->bi[i] = -1;
    }
    return 0;
}
