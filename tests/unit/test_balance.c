/* Unit tests of the solver's measured load balance (stages/solve/balance.c): the cuts move
 * halfway towards the ones that equalise the threads' measured times, and stay put when a time
 * is missing; the streaming loops' shared cut sums each thread's reports over a step and
 * ignores reports from a region of another thread count, and its loops visit every particle
 * once; the pair passes' claims with stealing hand out every particle exactly once, whether one
 * thread or several claim. */
#include "../../stages/solve/balance.c"

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

static solver s; /* big */

static void balance_reset(void) {
    balance_free(&s.bal);
    memset(&s, 0, sizeof s);
}

/* Thread 0 took twice as long per particle as thread 1: its share moves from 1/2 halfway to
 * the 1/3 that would have equalised the times, and repeated rounds with times that follow the
 * work converge there. A missing time leaves the cut as it is. */
static void test_rebalance_moves_halfway(void **state) {
    (void)state;
    balance_reset();
    double *cut = balance_cuts(&s, BALANCE_WALL, 2);
    assert_non_null(cut);
    assert_true(cut[0] == 0 && cut[1] == 0.5 && cut[2] == 1);
    size_t n = 1000;
    for (int r = 0; r < 30; r++) {
        size_t d0 = balance_cut_bound(cut, 2, n, 1), done[2] = {d0, n - d0};
        double tm[2] = {2e-6 * (double)done[0], 1e-6 * (double)done[1]};
        double before = cut[1];
        balance_adjust(cut, tm, done, n, 2);
        if (r == 0) assert_true(fabs(cut[1] - 0.5 * (0.5 + 1.0 / 3)) < 1e-12);
        assert_true(cut[1] <= before); /* towards 1/3, never past it */
        assert_true(cut[1] >= 1.0 / 3 - 2e-3);
    }
    assert_true(fabs(cut[1] - 1.0 / 3) < 2e-3);
    double tm[2] = {0, 1e-3}, keep = cut[1];
    size_t done[2] = {300, 700};
    balance_adjust(cut, tm, done, n, 2);
    assert_true(cut[1] == keep);
    balance_reset();
}

/* A new thread count starts every kind of cut afresh, equal. */
static void test_cuts_follow_thread_count(void **state) {
    (void)state;
    balance_reset();
    double *cut = balance_cuts(&s, 1, 2);
    assert_non_null(cut);
    cut[1] = 0.2;
    cut = balance_cuts(&s, 1, 3);
    assert_non_null(cut);
    for (int t = 0; t <= 3; t++) assert_true(fabs(cut[t] - t / 3.0) < 1e-15);
    balance_reset();
}

/* Two threads report their streaming loops' times (thread 0 three times as slow per particle)
 * over a step of two loops; the step's rebalance moves the cut by the sums, and clears them:
 * a second rebalance with nothing reported leaves the cut. A report from a region of one
 * thread is ignored. */
static void test_stream_cut_sums_a_step(void **state) {
    (void)state;
    balance_reset();
    double *cut = balance_stream_cut(&s, 2);
    assert_non_null(cut);
    assert_true(cut[1] == 0.5);
    for (int loop = 0; loop < 2; loop++) {
#pragma omp parallel num_threads(2)
        {
            int t = omp_get_thread_num();
            if (omp_get_num_threads() == 2) balance_stream_add(&s, t == 0 ? 3e-6 : 1e-6, 100);
        }
    }
#pragma omp parallel num_threads(1)
    balance_stream_add(&s, 1.0, 5); /* one thread of two: ignored */
    assert_true(s.bal.stream[0].tm == 6e-6 && s.bal.stream[0].done == 200);
    assert_true(s.bal.stream[1].tm == 2e-6 && s.bal.stream[1].done == 200);
    balance_stream_adjust(&s);
    assert_true(fabs(cut[1] - 0.5 * (0.5 + 0.25)) < 1e-12);
    assert_true(s.bal.stream[0].tm == 0 && s.bal.stream[1].done == 0);
    balance_stream_adjust(&s);
    assert_true(fabs(cut[1] - 0.375) < 1e-12);
    balance_reset();
}

/* marks the particles of one block, once each */
static void balance_mark(solver *sv, size_t i0, size_t i1, void *arg) {
    (void)sv;
    int *seen = arg;
    for (size_t i = i0; i < i1; i++) seen[i]++;
}

/* A streaming loop (balance_stream_for) visits every particle exactly once, on the streaming cut
 * however uneven, and reports each thread's block to the step's sums. */
static void test_stream_for_covers_once(void **state) {
    (void)state;
    size_t n = 5003;
    int *seen = calloc(n, sizeof *seen);
    assert_non_null(seen);
    for (int nt = 1; nt <= 3; nt++) {
        balance_reset();
        s.ps.n = n;
        omp_set_num_threads(nt);
        double *cut = balance_stream_cut(&s, nt);
        assert_non_null(cut);
        for (int t = 1; t < nt; t++) cut[t] = 0.1 * t;
        memset(seen, 0, n * sizeof *seen);
        assert_int_equal(balance_stream_for(&s, balance_mark, seen), 0);
        size_t done = 0;
        for (int t = 0; t < nt; t++) done += s.bal.stream[t].done;
        assert_int_equal(done, n);
        for (size_t i = 0; i < n; i++) assert_int_equal(seen[i], 1);
    }
    free(seen);
    balance_reset();
}

/* Claims over blocks cut at 0.3: every particle is handed out exactly once, whether thread 0
 * claims alone (its own block from the front in shrinking chunks, then the other block from
 * its back) or nt threads claim together. */
static void balance_claim_all(int nt, size_t n, int *seen) {
    double cut[SOL_MAX_THREADS + 1];
    cut[0] = 0;
    for (int t = 1; t < nt; t++) cut[t] = t == 1 ? 0.3 : 0.3 + 0.7 * (t - 1) / (nt - 1);
    cut[nt] = 1;
    balance_span *sp = aligned_alloc(64, (size_t)nt * sizeof *sp);
    assert_non_null(sp);
    balance_spans_start(sp, cut, nt, n);
#pragma omp parallel num_threads(nt)
    {
        size_t i0, i1;
        while (balance_span_claim(sp, nt, &i0, &i1))
            for (size_t i = i0; i < i1; i++) {
#pragma omp atomic
                seen[i]++;
            }
    }
    free(sp);
}

static void test_span_claims_cover_once(void **state) {
    (void)state;
    size_t n = 10007;
    int *seen = calloc(n, sizeof *seen);
    assert_non_null(seen);
    /* thread 0 alone, in order: first its own block [0, 3002) */
    double cut[3] = {0, 0.3, 1};
    balance_span sp[2];
    balance_spans_start(sp, cut, 2, n);
    size_t i0, i1, next = 0;
    int own = 1;
    while (balance_span_claim(sp, 2, &i0, &i1)) {
        assert_true(i1 > i0);
        if (own && i0 != next) own = 0; /* stealing began */
        if (own) {
            assert_true(i0 == next && i1 <= 3002);
            assert_true(i1 - i0 >= 128 || i1 == 3002);
            next = i1;
        }
        for (size_t i = i0; i < i1; i++) seen[i]++;
    }
    assert_int_equal(next, 3002);
    for (size_t i = 0; i < n; i++) assert_int_equal(seen[i], 1);
    for (int nt = 2; nt <= 4; nt++) {
        memset(seen, 0, n * sizeof *seen);
        balance_claim_all(nt, n, seen);
        for (size_t i = 0; i < n; i++) assert_int_equal(seen[i], 1);
    }
    free(seen);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rebalance_moves_halfway),
        cmocka_unit_test(test_cuts_follow_thread_count),
        cmocka_unit_test(test_stream_cut_sums_a_step),
        cmocka_unit_test(test_stream_for_covers_once),
        cmocka_unit_test(test_span_claims_cover_once),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
