/* Unit tests of the pair loop's viscous terms (stages/solve/interact.c) against the formulas in
 * double precision, on two particles far from any wall:
 *   Monaghan (SPHERA v9 eq. 2.7, Monaghan 2005): a_i = -m_j Pi_ij grad_i W_ij for an approaching
 *     pair, Pi_ij = -alpha c0 h (v_ij . r_ij) / ((r^2 + eta^2) rho_mean), rho_mean the mean of
 *     rho_i and rho_j; zero for a receding pair;
 *   Morris: a_i = m_j nu (1/rho_i + 1/rho_j) (r . grad_i W_ij) / (r^2 + eta^2) v_ij.
 * The pair loop sums in float32 and writes 1/rho_mean as the mean of 1/rho_i and 1/rho_j, so
 * the tolerance is float32 rounding plus that second-order difference (1e-4 relative here). */
#include "../../stages/solve/interact.c"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "../../stages/solve/balance.c"
#include "../../stages/solve/bed.c"
#include "../../stages/solve/cells.c"
#include "../../stages/solve/visibility.c"

static solver s; /* big */

/* two particles 0.8 h apart along a direction in the x-y plane, the second one 1 % denser,
 * with velocities v0, v1 (2D, cubic kernel, no gravity, zero pressure) */
static void pair_scene(double alpha, double nu, const double v0[2], const double v1[2]) {
    memset(&s, 0, sizeof s);
    log_init("test");
    log_set_quiet(1);
    s.par.dim = 2;
    s.par.vert = 1;
    s.par.h = 0.013;
    s.par.R = 2 * s.par.h;
    s.par.dx = 0.01;
    s.par.rho0 = 1000;
    s.par.c0 = 30;
    s.par.alpha = alpha;
    s.par.nu = nu;
    s.par.ph = (alpha > 0 ? PH_ALPHA : 0) | (nu > 0 ? PH_NU : 0); /* as phys_setup sets them */
    s.case_path = "test.ini";
    s.cs.has_box = 1;
    s.cs.box_hi[0] = s.cs.box_hi[1] = 0.2;
    kern_init(&s.par.k, KERN_CUBIC, 2, s.par.h);
    assert_int_equal(part_alloc(&s.ps, 2, 2), 0);
    s.ps.n = 2;
    const double dir[2] = {0.6, 0.8}, r = 0.8 * s.par.h;
    for (int i = 0; i < 2; i++) {
        s.ps.x[0][i] = 0.1 + i * r * dir[0];
        s.ps.x[1][i] = 0.1 + i * r * dir[1];
        s.ps.v[0][i] = i ? v1[0] : v0[0];
        s.ps.v[1][i] = i ? v1[1] : v0[1];
        s.ps.rho[i] = i ? 1010 : 1000;
        s.ps.p[i] = 0;
        s.ps.mass[i] = 0.1;
        s.ps.id[i] = i;
    }
    assert_int_equal(cells_setup(&s), 0);
    assert_int_equal(cells_sort(&s), 0);
    for (int a = 0; a < 3; a++) s.a[a] = calloc(3, sizeof(double));
    s.drho = calloc(3, sizeof(double));
    s.sa.bt_of = calloc(3, sizeof *s.sa.bt_of); /* no face within R */
    assert_int_equal(interact_alloc(&s), 0);
}

static void pair_free(void) {
    for (int a = 0; a < 3; a++) free(s.a[a]);
    free(s.drho);
    free(s.sa.bt_of);
    interact_free(&s);
    for (int k = 0; k < SOL_SPARES; k++) free(s.alt_f64[k]);
    free(s.alt_id);
    free(s.alt_kind);
    cells_free(&s.grid);
    balance_free(&s.bal);
    part_free(&s.ps);
}

/* the slot of the particle with id `id` (the sort may reorder them) */
static size_t slot_of(int id) { return s.ps.id[0] == id ? 0 : 1; }

/* the viscous acceleration of particle 0 from the formulas above, in double */
static void expected_accel(double alpha, double nu, double out[2]) {
    size_t i = slot_of(0), j = slot_of(1);
    double r[2], v[2];
    for (int a = 0; a < 2; a++) {
        r[a] = s.ps.x[a][i] - s.ps.x[a][j];
        v[a] = s.ps.v[a][i] - s.ps.v[a][j];
    }
    double r2 = r[0] * r[0] + r[1] * r[1], eta2 = 0.01 * s.par.h * s.par.h;
    double dwr = kern_dwr(&s.par.k, sqrt(r2)), vr = v[0] * r[0] + v[1] * r[1];
    double rhoi = s.ps.rho[i], rhoj = s.ps.rho[j], mj = s.ps.mass[j];
    double rho_mean = 0.5 * (rhoi + rhoj);
    double pi_ij = vr < 0 ? -alpha * s.par.c0 * s.par.h * vr / ((r2 + eta2) * rho_mean) : 0;
    double fv = nu * mj * (1 / rhoi + 1 / rhoj) * dwr * r2 / (r2 + eta2);
    for (int a = 0; a < 2; a++) out[a] = -mj * pi_ij * dwr * r[a] + fv * v[a];
}

static void check_accel(double alpha, double nu, const double v0[2], const double v1[2]) {
    pair_scene(alpha, nu, v0, v1);
    assert_true(interact(&s, SOL_MOMENTUM) >= 0);
    double want[2];
    expected_accel(alpha, nu, want);
    size_t i = slot_of(0);
    double scale = fabs(want[0]) + fabs(want[1]);
    assert_true(scale > 0);
    for (int a = 0; a < 2; a++) {
        double got = s.a[a][i];
        if (fabs(got - want[a]) > 1e-4 * scale)
            fail_msg("axis %d: pair loop %.9g, formula %.9g (ratio %.6g)", a, got, want[a],
                     got / want[a]);
    }
    pair_free();
}

/* Monaghan: the mean density, not the sum of the inverses (alpha would act twice) */
static void test_monaghan_mean_density(void **st) {
    (void)st;
    const double v0[2] = {0.3, 0.5}, v1[2] = {-0.2, -0.1}; /* approaching */
    check_accel(0.1, 0, v0, v1);
}

/* Monaghan acts on approaching pairs only */
static void test_monaghan_receding_pair(void **st) {
    (void)st;
    const double v0[2] = {-0.3, -0.5}, v1[2] = {0.2, 0.1};
    pair_scene(0.1, 0, v0, v1);
    assert_true(interact(&s, SOL_MOMENTUM) >= 0);
    size_t i = slot_of(0);
    assert_true(s.a[0][i] == 0 && s.a[1][i] == 0);
    pair_free();
}

/* Morris's laminar viscosity with (1/rho_i + 1/rho_j) */
static void test_morris(void **st) {
    (void)st;
    const double v0[2] = {0.3, -0.5}, v1[2] = {-0.2, 0.4};
    check_accel(0, 1e-3, v0, v1);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_monaghan_mean_density),
        cmocka_unit_test(test_monaghan_receding_pair),
        cmocka_unit_test(test_morris),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
