/* Measured load balance of the solver's parallel loops (solver.h: balance_cuts, balance_stream_cut,
 * balance_span_claim). Per kind of loop, the cuts of the particle range among the threads start
 * equal and, after each loop that reports its threads' times, move halfway towards the cuts
 * that would have equalised them, from each thread's measured time per particle. Which thread
 * handles a particle never changes its result, so the balance moves work, not numbers. */
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "solver.h"

int balance_threads(void) {
    int nt = omp_get_max_threads();
    return nt < SOL_MAX_THREADS ? nt : SOL_MAX_THREADS;
}

double *balance_cuts(solver *s, int kind, int nt) {
    balance_set *b = &s->bal;
    if (b->nt != nt) {
        for (int k = 0; k < BALANCE_N; k++) {
            free(b->cut[k]);
            b->cut[k] = NULL;
        }
        b->nt = nt;
    }
    if (!b->cut[kind]) {
        b->cut[kind] = malloc((size_t)(nt + 1) * sizeof(double));
        if (!b->cut[kind]) return NULL;
        for (int t = 0; t <= nt; t++) b->cut[kind][t] = (double)t / nt;
    }
    return b->cut[kind];
}

void balance_free(balance_set *b) {
    for (int k = 0; k < BALANCE_N; k++) free(b->cut[k]);
    free(b->stream);
    memset(b, 0, sizeof *b);
}

double *balance_stream_cut(solver *s, int nt) {
    double *cut = balance_cuts(s, BALANCE_STREAM, nt);
    balance_set *b = &s->bal;
    if (cut && !b->stream) {
        b->stream = aligned_alloc(64, (size_t)SOL_MAX_THREADS * sizeof *b->stream);
        if (!b->stream) return NULL;
        memset(b->stream, 0, (size_t)SOL_MAX_THREADS * sizeof *b->stream);
    }
    return cut;
}

void balance_stream_add(solver *s, double tm, size_t done) {
    if (!s->bal.stream || omp_get_num_threads() != s->bal.nt) return;
    balance_slot *q = &s->bal.stream[omp_get_thread_num()];
    q->tm += tm;
    q->done += done;
}

int balance_stream_for(solver *s, void (*fn)(solver *s, size_t i0, size_t i1, void *arg),
                   void *arg) {
    size_t n = s->ps.n;
    const int nt = balance_threads();
    const double *cut = balance_stream_cut(s, nt);
    if (!cut) return -1;
#pragma omp parallel num_threads(nt)
    {
        double w0 = omp_get_wtime();
        size_t i0, i1;
        balance_cut_range(cut, nt, n, &i0, &i1);
        fn(s, i0, i1, arg);
        balance_stream_add(s, omp_get_wtime() - w0, i1 - i0);
    }
    return 0;
}

void balance_stream_adjust(solver *s) {
    balance_set *b = &s->bal;
    if (!b->stream || !b->cut[BALANCE_STREAM]) return;
    double tm[SOL_MAX_THREADS];
    size_t done[SOL_MAX_THREADS], all = 0;
    for (int t = 0; t < b->nt; t++) {
        tm[t] = b->stream[t].tm;
        done[t] = b->stream[t].done;
        all += done[t];
        b->stream[t].tm = 0;
        b->stream[t].done = 0;
    }
    if (all > 0) balance_adjust(b->cut[BALANCE_STREAM], tm, done, all, b->nt);
}

void balance_adjust(double *cut, const double *tm, const size_t *done, size_t n, int nt) {
    double rate[SOL_MAX_THREADS], total = 0;
    for (int t = 0; t < nt; t++) {
        if (!(tm[t] > 0)) return;
        rate[t] = (double)done[t] / ((double)n * tm[t]);
        total += rate[t];
    }
    if (!(total > 0)) return;
    double at = 0;
    for (int t = 0; t < nt - 1; t++) {
        at += rate[t] / total; /* the cut that equalises the predicted times */
        cut[t + 1] = 0.5 * (cut[t + 1] + at);
    }
}

enum { BALANCE_SPAN_MIN = 128 }; /* the smallest claim, in particles */

void balance_spans_start(balance_span *sp, const double *cut, int nt, size_t n) {
    for (int t = 0; t < nt; t++) {
        uint64_t f = balance_cut_bound(cut, nt, n, t), b = balance_cut_bound(cut, nt, n, t + 1);
        atomic_store_explicit(&sp[t].fb, f | b << 32, memory_order_relaxed);
    }
}

/* Claims the next particles of span sp: from the front, a quarter of the unclaimed part (a
 * thread's own block), or from the back, half of it (stealing); at least BALANCE_SPAN_MIN, or all
 * that is left. Returns 0 when nothing was left. */
static int balance_span_take(balance_span *sp, int from_back, size_t *i0, size_t *i1) {
    uint64_t v = atomic_load_explicit(&sp->fb, memory_order_relaxed);
    for (;;) {
        uint64_t f = v & 0xffffffffu, b = v >> 32;
        if (f >= b) return 0;
        uint64_t rem = b - f;
        /* own block: a quarter of what is left; stolen: half of it */
        uint64_t k = from_back ? rem / 2 : rem / 4;
        if (k < BALANCE_SPAN_MIN) k = rem < BALANCE_SPAN_MIN ? rem : BALANCE_SPAN_MIN;
        uint64_t nv = from_back ? f | (b - k) << 32 : (f + k) | b << 32;
        if (atomic_compare_exchange_weak_explicit(&sp->fb, &v, nv, memory_order_relaxed,
                                                  memory_order_relaxed)) {
            *i0 = from_back ? b - k : f;
            *i1 = from_back ? b : f + k;
            return 1;
        }
    }
}

int balance_span_claim(balance_span *sp, int nt, size_t *i0, size_t *i1) {
    /* a region with fewer than nt threads leaves blocks without an owner: they are stolen */
    int t = omp_get_thread_num();
    if (balance_span_take(&sp[t], 0, i0, i1)) return 1;
    for (int u = 1; u < nt; u++)
        if (balance_span_take(&sp[(t + u) % nt], 1, i0, i1)) return 1;
    return 0;
}
