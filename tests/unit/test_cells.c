/* Unit tests of the solver's cell sort (stages/solve/cells.c). After every sort, each cell's
 * particles are the ones in it, every per-particle array has moved with its particle, and
 * the order is the reference one, computed here the simple way: after the global sort, each
 * cell's particles in their previous order (a stable sort); after the local sort, every
 * particle whose old slot lies among its cell's new slots keeps it, and the slots given up go,
 * in order, to the cell's other particles, in the order of their old slots (the fewest moves).
 * Sorts follow small moves (the local sort), a jump across the domain and a wrap over a
 * periodic y edge (the local sort gives up and the global one runs), a change of the particle
 * count, a first sort of particles in no order; on 1, 2 and 3 threads, in 2D and 3D, with and
 * without Heun's stage copies, with the threads' blocks equal or far from equal (the streaming
 * cut, which the local sort's cell ownership follows). */
#include "../../stages/solve/cells.c"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "../../stages/solve/balance.c" /* the threads' cuts, without the rest of the solver */

static solver s; /* big */
static uint64_t rng = 12345;

static double cells_uniform(void) { /* 0 <= u < 1 */
    rng = rng * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(rng >> 11) / 9007199254740992.0;
}

/* A box 24 x 12 (x 8) with cells of 1 and n particles at random (in no cell order): the state
 * arrays hold values that identify the particle; stage: Heun's stage copies too. */
static void cells_scene(int dim, size_t n, int periodic_y, int stage) {
    memset(&s, 0, sizeof s);
    log_init("test");
    log_set_quiet(1);
    s.par.dim = dim;
    s.par.vert = dim - 1;
    s.par.R = 1;
    s.case_path = "test.ini";
    s.cs.has_box = 1;
    double hi[3] = {24, 12, 8};
    for (int a = 0; a < dim; a++) {
        s.cs.box_lo[a] = 0;
        s.cs.box_hi[a] = hi[a];
    }
    if (periodic_y) {
        s.cs.periodic[1] = 1;
        s.cs.periodic_lo[1] = 0;
        s.cs.periodic_hi[1] = hi[1];
    }
    assert_int_equal(part_alloc(&s.ps, dim, n), 0);
    s.ps.n = n;
    for (size_t i = 0; i < n; i++) {
        for (int a = 0; a < dim; a++) {
            s.ps.x[a][i] = hi[a] * cells_uniform();
            s.ps.v[a][i] = (double)i + 0.1 * a;
        }
        s.ps.rho[i] = 1000 + (double)i;
        s.ps.p[i] = 2.0 * (double)i;
        s.ps.mass[i] = 1 + (double)i;
        s.ps.id[i] = (int32_t)i;
        s.ps.kind[i] = (uint8_t)(i % 3);
    }
    if (stage) {
        s.carry.live = 1;
        for (int a = 0; a < dim; a++) {
            s.x0[a] = malloc((n + 1) * sizeof(double));
            s.v0[a] = malloc((n + 1) * sizeof(double));
            s.a0[a] = malloc((n + 1) * sizeof(double));
            for (size_t i = 0; i < n; i++) {
                s.x0[a][i] = -(double)i - a;
                s.v0[a][i] = 3.0 * (double)i + a;
                s.a0[a][i] = 5.0 * (double)i + a;
            }
        }
        s.rho0v = malloc((n + 1) * sizeof(double));
        s.drho0 = malloc((n + 1) * sizeof(double));
        for (size_t i = 0; i < n; i++) {
            s.rho0v[i] = 7.0 * (double)i;
            s.drho0[i] = 11.0 * (double)i;
        }
        /* registered as integrate_alloc does: the sort carries what s.carry lists */
        for (int a = 0; a < dim; a++) {
            sol_carry_add(&s.carry, &s.x0[a]);
            sol_carry_add(&s.carry, &s.v0[a]);
            sol_carry_add(&s.carry, &s.a0[a]);
        }
        sol_carry_add(&s.carry, &s.rho0v);
        sol_carry_add(&s.carry, &s.drho0);
    }
    assert_int_equal(cells_setup(&s), 0);
}

static void scene_free(void) {
    for (int a = 0; a < 3; a++) {
        free(s.x0[a]);
        free(s.v0[a]);
        free(s.a0[a]);
    }
    free(s.rho0v);
    free(s.drho0);
    for (int k = 0; k < SOL_SPARES; k++) free(s.alt_f64[k]);
    free(s.alt_id);
    free(s.alt_kind);
    cells_free(&s.grid);
    balance_free(&s.bal);
    part_free(&s.ps);
}

/* the reference order: by cell, then by index (qsort on packed keys) */
static int cells_cmp(const void *a, const void *b) {
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

/* The local sort's reference order (ids into want), from the particles' new cells cell[i] (in
 * their old slots i) and the cell starts of the last sort: a particle keeps its slot when it
 * is one of its cell's new slots, and the slots given up go to the cell's other particles in
 * the order of their old slots. */
static void cells_fewest_moves(const uint32_t *cell, int32_t *want) {
    const cells_grid *g = &s.grid;
    size_t n = s.ps.n, nc = g->ncell;
    size_t *ns = calloc(nc + 1, sizeof *ns), *hole = malloc((n + 1) * sizeof *hole);
    for (size_t i = 0; i < n; i++) ns[cell[i] + 1]++;
    for (size_t c = 0; c < nc; c++) ns[c + 1] += ns[c];
    for (size_t c = 0; c < nc; c++) {
        size_t nh = 0;
        for (size_t j = ns[c]; j < ns[c + 1]; j++) {
            if (cell[j] == c) want[j] = s.ps.id[j];
            else hole[nh++] = j;
        }
        size_t k = 0;
        for (size_t i = 0; i < n; i++)
            if (cell[i] == c && (i < ns[c] || i >= ns[c + 1])) want[hole[k++]] = s.ps.id[i];
        assert_int_equal(k, nh);
    }
    free(ns);
    free(hole);
}

/* Sorts, and checks the order against the reference of the sort that ran (the global or the
 * local one) and every array against its particle's values before the sort (found by id). */
static void cells_sort_and_check(void) {
    size_t n = s.ps.n, nid = 0;
    int dim = s.par.dim;
    for (size_t i = 0; i < n; i++) nid = (size_t)s.ps.id[i] + 1 > nid ? (size_t)s.ps.id[i] + 1 : nid;
    uint64_t *key = malloc((n + 1) * sizeof *key);
    int nf = 0;
    double **fld[CELLS_FIELDS_MAX];
    nf = cells_fields(&s, fld);
    double *byid = malloc(((size_t)nf * nid + 1) * sizeof(double));
    uint8_t *kind = malloc(nid + 1);
    for (size_t i = 0; i < n; i++) {
        key[i] = (uint64_t)cells_cell_of(&s.grid, dim, s.ps.x, i) << 32 | i;
        size_t id = (size_t)s.ps.id[i];
        for (int f = 0; f < nf; f++) byid[(size_t)f * nid + id] = (*fld[f])[i];
        kind[id] = s.ps.kind[i];
    }
    int32_t *want = malloc((n + 1) * sizeof(int32_t)), *few = malloc((n + 1) * sizeof(int32_t));
    uint32_t *cell = malloc((n + 1) * sizeof *cell);
    for (size_t i = 0; i < n; i++) cell[i] = (uint32_t)(key[i] >> 32);
    int local = s.grid.act_n == n && n > 0; /* the local sort may run (the same count) */
    if (local) cells_fewest_moves(cell, few);
    qsort(key, n, sizeof *key, cells_cmp);
    for (size_t k = 0; k < n; k++) want[k] = s.ps.id[key[k] & 0xffffffffu];
    long globals = s.grid.global_sorts;
    assert_int_equal(cells_sort(&s), 0);
    if (local && s.grid.global_sorts == globals) memcpy(want, few, n * sizeof *want);
    nf = cells_fields(&s, fld); /* the arrays may have swapped with spares */
    for (size_t k = 0; k < n; k++) {
        assert_int_equal(s.ps.id[k], want[k]);
        size_t id = (size_t)s.ps.id[k];
        for (int f = 0; f < nf; f++) assert_true((*fld[f])[k] == byid[(size_t)f * nid + id]);
        assert_int_equal(s.ps.kind[k], kind[id]);
    }
    const cells_grid *g = &s.grid;
    assert_int_equal(g->start[g->ncell], n);
    for (size_t c = 0; c < g->ncell; c++) {
        assert_true(g->start[c] <= g->start[c + 1]);
        for (size_t i = g->start[c]; i < g->start[c + 1]; i++)
            assert_int_equal(cells_cell_of(g, dim, s.ps.x, i), c);
    }
    for (size_t i = 0; i < n; i++) /* cell_of keeps each slot's cell for the next sort */
        assert_int_equal(g->cell_of[i], cells_cell_of(g, dim, s.ps.x, i));
    free(key);
    free(byid);
    free(kind);
    free(want);
    free(few);
    free(cell);
}

/* every particle moves by up to amp cells along each axis, kept in the box (none wraps a
 * periodic axis) */
static void cells_move(double amp) {
    for (size_t i = 0; i < s.ps.n; i++)
        for (int a = 0; a < s.par.dim; a++) {
            double L = s.cs.box_hi[a], x = s.ps.x[a][i] + amp * (2 * cells_uniform() - 1);
            s.ps.x[a][i] = fmin(fmax(x, 0), L * (1 - 1e-12));
        }
}

/* Sets the streaming cut for round r: equal in the first rounds, then thread 0 with a tenth
 * of the particles, then the last thread with a tenth (as after a slow core's times). */
static void cells_uneven_cut(int threads, int r) {
    double *cut = balance_stream_cut(&s, threads);
    assert_non_null(cut);
    for (int t = 1; t < threads; t++)
        cut[t] = r < 4 ? (double)t / threads
                 : r < 8 ? 0.1 + 0.9 * (t - 1) / (threads - 1)
                         : 0.9 * t / (threads - 1);
}

/* rounds of small moves and sorts: after the first sort, the local sort every time */
static void cells_rounds(int dim, size_t n, int stage, int threads) {
    omp_set_num_threads(threads);
    cells_scene(dim, n, 0, stage);
    cells_sort_and_check(); /* in no order: the global sort */
    assert_int_equal(s.grid.global_sorts, 1);
    for (int r = 0; r < 12; r++) {
        cells_uneven_cut(threads, r);
        cells_move(0.4);
        cells_sort_and_check();
    }
    assert_int_equal(s.grid.global_sorts, 1);
    scene_free();
}

static void test_local_sort_2d(void **state) {
    (void)state;
    for (int t = 1; t <= 3; t++) cells_rounds(2, 3000, 0, t);
}

static void test_local_sort_3d(void **state) {
    (void)state;
    for (int t = 1; t <= 3; t++) cells_rounds(3, 6000, 0, t);
}

static void test_local_sort_stage_copies(void **state) {
    (void)state;
    cells_rounds(2, 2000, 1, 2);
    cells_rounds(3, 3000, 1, 3);
}

/* Moves the particles (cells_move 0.3), sorts and checks the order; the global sort must have
 * run global_sorts times in all since the scene was made. */
static void move_sort_expect(int global_sorts) {
    cells_move(0.3);
    cells_sort_and_check();
    assert_int_equal(s.grid.global_sorts, global_sorts);
}

/* A 2D scene of 3000 particles on 2 threads, sorted, moved and sorted again. */
static void scene_2d_sorted_twice(void) {
    omp_set_num_threads(2);
    cells_scene(2, 3000, 0, 0);
    cells_sort_and_check();
    cells_move(0.3);
    cells_sort_and_check();
}

/* A particle that jumps across the domain, then one that wraps over the periodic y edge: the
 * local sort cannot place them on every thread count (their old slots are far from the cells
 * they reach), so the global sort runs instead, on any thread count (the same order). */
static void test_far_moves_fall_back(void **state) {
    (void)state;
    for (int t = 1; t <= 3; t++) {
        omp_set_num_threads(t);
        cells_scene(2, 2500, 1, 0);
        cells_sort_and_check();
        move_sort_expect(1);
        size_t i = s.ps.n / 3;
        s.ps.x[0][i] = 23.5 - s.ps.x[0][i] * 0.5;
        s.ps.x[1][i] = 11.5 - s.ps.x[1][i] * 0.5;
        cells_sort_and_check();
        assert_int_equal(s.grid.global_sorts, 2);
        for (size_t k = 0; k < s.ps.n; k++) /* the first particle in the top row, to the bottom */
            if (s.ps.x[1][k] >= 11.05) {
                s.ps.x[1][k] -= 11.1;
                break;
            }
        cells_sort_and_check();
        assert_int_equal(s.grid.global_sorts, 3);
        move_sort_expect(3);
        scene_free();
    }
}

/* Particles removed (as the outflow does, keeping the order): the count changed, so the global
 * sort runs, and the local one again after it. */
static void test_count_change(void **state) {
    (void)state;
    scene_2d_sorted_twice();
    size_t k = 0;
    part_set *ps = &s.ps;
    for (size_t i = 0; i < ps->n; i++)
        if (i % 7 != 3) part_move(ps, k++, i);
    ps->n = k;
    cells_sort_and_check();
    assert_int_equal(s.grid.global_sorts, 2);
    move_sort_expect(2);
    scene_free();
}

/* A restart (out_restart): the particles in the checkpoint's order, a fresh grid and the last
 * sort's cells from the checkpoint (cells_resume). The next sort is the local one, in the order
 * of the uninterrupted run; cells that do not fit are refused, and the global sort runs. */
static void test_resume_after_restart(void **state) {
    (void)state;
    scene_2d_sorted_twice();
    size_t n = s.ps.n;
    int32_t *cells = malloc(n * sizeof *cells), *id = malloc(n * sizeof *id);
    double *x[2];
    for (size_t i = 0; i < n; i++) {
        cells[i] = (int32_t)s.grid.cell_of[i];
        id[i] = s.ps.id[i];
    }
    for (int a = 0; a < 2; a++) {
        x[a] = malloc(n * sizeof(double));
        memcpy(x[a], s.ps.x[a], n * sizeof(double));
    }
    uint64_t seed = rng;
    move_sort_expect(1); /* the uninterrupted run */
    int32_t *want = malloc(n * sizeof *want);
    memcpy(want, s.ps.id, n * sizeof *want);
    for (int round = 0; round < 2; round++) { /* the restart: the checkpoint's state */
        for (size_t i = 0; i < n; i++) s.ps.id[i] = id[i];
        for (int a = 0; a < 2; a++) memcpy(s.ps.x[a], x[a], n * sizeof(double));
        cells_free(&s.grid);
        assert_int_equal(cells_setup(&s), 0);
        if (round == 0) {
            assert_int_equal(cells_resume(&s, cells, n), 0);
        } else { /* not ascending: refused */
            int32_t c = cells[10];
            cells[10] = cells[11] + 1;
            assert_int_equal(cells_resume(&s, cells, n), -1);
            cells[10] = c;
        }
        rng = seed;
        move_sort_expect(round);
        if (round == 0)
            for (size_t i = 0; i < n; i++) assert_int_equal(s.ps.id[i], want[i]);
    }
    free(cells);
    free(id);
    free(want);
    for (int a = 0; a < 2; a++) free(x[a]);
    scene_free();
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_local_sort_2d),
        cmocka_unit_test(test_local_sort_3d),
        cmocka_unit_test(test_local_sort_stage_copies),
        cmocka_unit_test(test_far_moves_fall_back),
        cmocka_unit_test(test_count_change),
        cmocka_unit_test(test_resume_after_restart),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
