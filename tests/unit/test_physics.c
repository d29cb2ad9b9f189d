/* Unit tests of the solver's physics table (stages/solve/physics.c): every row's case keys are
 * keys of common/case.c's tables; a word family's rows are its key's words, in order, and a case
 * giving a word picks its row; phys_setup copies the rows' parameters, sets the pair loop's bits
 * of the rows that are on, initialises the kernel, runs the checks (a warning, an error) and
 * describes the physics in the log's words. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "../../stages/solve/physics.c"
/* what the integrators' steps (the integrator rows) need, without the rest of the solver */
#include "../../stages/solve/balance.c"
#include "../../stages/solve/bed.c"
#include "../../stages/solve/cells.c"
#include "../../stages/solve/check.c"
#include "../../stages/solve/integrate.c"
#include "../../stages/solve/interact.c"
#include "../../stages/solve/visibility.c"
#include "../../stages/solve/wall.c"
#include "../../stages/solve/wall_sa.c"

static solver s; /* big */

/* Calls fn for each "[section] key" of a row's keys ("[fluid] nu, [numerics] cv, cfl": a key
 * without a section is in the last one named). */
static void each_key(const char *keys, void (*fn)(const char *section, const char *key)) {
    char sec[64] = "", buf[256];
    snprintf(buf, sizeof buf, "%s", keys);
    for (char *tok = strtok(buf, ","); tok; tok = strtok(NULL, ",")) {
        while (*tok == ' ') tok++;
        if (*tok == '[') {
            char *end = strchr(tok, ']');
            assert_non_null(end);
            snprintf(sec, sizeof sec, "%.*s", (int)(end - tok - 1), tok + 1);
            tok = end + 1;
            while (*tok == ' ') tok++;
        }
        assert_true(sec[0] && tok[0]);
        fn(sec, tok);
    }
}

static int find_key(const char *section, const char *key, case_key_info *out) {
    for (int i = 0; case_key_info_at(i, out) == 0; i++)
        if (strcmp(out->section, section) == 0 && strcmp(out->key, key) == 0) return 1;
    return 0;
}

static void key_exists(const char *section, const char *key) {
    case_key_info k;
    if (!find_key(section, key, &k))
        fail_msg("[%s] %s is not a key of common/case.c", section, key);
}

/* every row names its family, its keys (keys of the case file), its log text; an on/off row its
 * own pair-loop bit, an integrator its step */
static void test_rows(void **st) {
    (void)st;
    int seen[PHYS_FAMILIES] = {0}, bits = 0;
    for (int k = 0; k < phys_nvariants; k++) {
        const phys_variant *v = &phys_variants[k];
        assert_true(v->family >= 0 && v->family < PHYS_FAMILIES);
        assert_true(v->name && v->name[0] && v->log && v->log[0] && v->keys);
        each_key(v->keys, key_exists);
        seen[v->family]++;
        int word = phys_families[v->family].word;
        assert_int_equal(word, v->word != PHYS_ONOFF);
        if (!word) { /* its own bit, or none (a term outside the pair loop) */
            assert_true((v->ph & PH_ALL) == v->ph && !(bits & v->ph));
            bits |= v->ph;
            assert_true(v->case_at > 0 && v->par_at > 0);
        }
        if (v->family == PHYS_INTEGRATOR) assert_true(v->step && v->cfl_max > 0 && v->above);
    }
    assert_int_equal(bits, PH_ALL);
    for (int f = 0; f < PHYS_FAMILIES; f++) {
        assert_true(seen[f] > 0);
        if (phys_families[f].word) each_key(phys_families[f].key, key_exists);
    }
}

/* a word family's rows are its key's words in order: the key's range text is their names
 * joined, and word k is row k's value */
static void test_words_are_rows(void **st) {
    (void)st;
    for (int f = 0; f < PHYS_FAMILIES; f++) {
        if (!phys_families[f].word) continue;
        const phys_variant *row[16] = {0};
        int n = 0;
        for (int k = 0; k < phys_nvariants; k++)
            if (phys_variants[k].family == f) {
                int w = phys_variants[k].word;
                assert_true(w >= 0 && w < 16 && !row[w]);
                row[w] = &phys_variants[k];
                n++;
            }
        char want[256] = "";
        for (int w = 0; w < n; w++) {
            if (!row[w]) fail_msg("%s: no row for word %d", phys_families[f].name, w);
            size_t len = strlen(want);
            snprintf(want + len, sizeof want - len, "%s%s",
                     w == 0 ? "" : w == n - 1 ? " or " : ", ", row[w]->name);
        }
        char sec[64], key[64];
        assert_int_equal(sscanf(phys_families[f].key, "[%63[^]]] %63s", sec, key), 2);
        case_key_info info;
        assert_true(find_key(sec, key, &info));
        if (strcmp(info.range, want) != 0)
            fail_msg("[%s] %s: the case file's words are %s, the physics rows %s", sec, key,
                     info.range, want);
    }
}

/* a case that gives a word: phys_setup picks that word's row (the family's case_at) */
static void test_case_word_picks_row(void **st) {
    (void)st;
    char dir[] = "/tmp/spate_test_physics_XXXXXX", path[128];
    assert_non_null(mkdtemp(dir));
    snprintf(path, sizeof path, "%s/case.ini", dir);
    log_init("test");
    log_set_quiet(1);
    for (int k = 0; k < phys_nvariants; k++) {
        const phys_variant *v = &phys_variants[k];
        if (v->word == PHYS_ONOFF) continue;
        char sec[64], key[64];
        assert_int_equal(sscanf(phys_families[v->family].key, "[%63[^]]] %63s", sec, key), 2);
        FILE *fp = fopen(path, "w");
        assert_non_null(fp);
        fprintf(fp, "[domain]\ndim = 2\ndx = 0.05\n[run]\nt_end = 1\n[%s]\n%s = %s\n", sec, key,
                v->name);
        fclose(fp);
        memset(&s, 0, sizeof s);
        assert_int_equal(case_load(path, &s.cs), 0);
        s.case_path = path;
        s.par.dim = 2;
        s.par.h = 0.065;
        s.par.cfl = 0.01;
        s.par.cv = 0.05;
        s.par.dt_min = 1e-9;
        assert_int_equal(phys_setup(&s), 0);
        assert_ptr_equal(s.par.pick[v->family], v);
        assert_true(phys_active(&s, v));
    }
    unlink(path);
    rmdir(dir);
}

/* a solver whose case has these coefficients and words (dim 2, h 0.013) */
static int setup_with(double alpha, double nu, double delta, int kernel, int integrator,
                      int eos, double cfl) {
    memset(&s, 0, sizeof s);
    log_init("test");
    log_set_quiet(1);
    case_defaults(&s.cs);
    s.case_path = "test.ini";
    s.cs.alpha = alpha;
    s.cs.nu = nu;
    s.cs.delta = delta;
    s.cs.kernel = kernel;
    s.cs.integrator = integrator;
    s.cs.eos = eos;
    s.par.dim = 2;
    s.par.h = 0.013;
    s.par.cfl = cfl;
    s.par.cv = 0.05;
    s.par.dt_min = 1e-9;
    return phys_setup(&s);
}

/* the parameters, the bits of the rows that are on, the picks, the kernel and the log text */
static void test_setup(void **st) {
    (void)st;
    char d[512];
    assert_int_equal(setup_with(0.02, 0, 0, KERN_CUBIC, CASE_INT_LEAPFROG, CASE_EOS_LINEAR, 0.2),
                     0);
    assert_int_equal(s.par.ph, PH_ALPHA);
    assert_true(s.par.alpha == 0.02 && s.par.nu == 0 && s.par.delta == 0);
    assert_int_equal(s.par.pick[PHYS_INTEGRATOR]->step == integrate_leapfrog, 1);
    assert_int_equal(s.par.integrator, CASE_INT_LEAPFROG);
    assert_null(s.par.pick[PHYS_VISCOSITY]);
    kern k;
    kern_init(&k, KERN_CUBIC, 2, 0.013);
    assert_true(s.par.k.type == KERN_CUBIC && s.par.k.sigma == k.sigma && s.par.k.R == k.R);
    phys_describe(&s, d, sizeof d);
    assert_string_equal(d, "cubic kernel, leapfrog, linear EOS, Monaghan viscosity alpha 0.02, "
                           "no density diffusion, elastic wall reaction x1");

    assert_int_equal(setup_with(0, 1e-6, 0.1, KERN_WENDLAND, CASE_INT_HEUN, CASE_EOS_TAIT, 0.2), 0);
    assert_int_equal(s.par.ph, PH_NU | PH_DELTA);
    assert_true(s.par.nu == 1e-6 && s.par.delta == 0.1 && s.par.eos == CASE_EOS_TAIT);
    assert_int_equal(s.par.pick[PHYS_INTEGRATOR]->step == integrate_heun, 1);
    kern_init(&k, KERN_WENDLAND, 2, 0.013);
    assert_true(s.par.k.type == KERN_WENDLAND && s.par.k.sigma == k.sigma);
    phys_describe(&s, d, sizeof d);
    assert_string_equal(d, "Wendland kernel, heun, Tait EOS, Morris viscosity nu 1e-06 m2/s, "
                           "delta-SPH diffusion delta 0.1, elastic wall reaction x1");

    assert_int_equal(setup_with(0, 0, 0, KERN_CUBIC, CASE_INT_EULER, CASE_EOS_LINEAR, 0.03), 0);
    assert_int_equal(s.par.ph, 0);
    phys_describe(&s, d, sizeof d);
    assert_string_equal(d, "cubic kernel, euler, linear EOS, inviscid, no density diffusion, "
                           "elastic wall reaction x1");
    /* the wall reaction off: no coefficient, no text */
    s.cs.wall_reaction = 0;
    assert_int_equal(phys_setup(&s), 0);
    assert_true(s.par.wall_reaction == 0);
    phys_describe(&s, d, sizeof d);
    assert_string_equal(d, "cubic kernel, euler, linear EOS, inviscid, no density diffusion");

    /* an on/off row without a pair-loop bit: copied and logged, no bit */
    memset(&s, 0, sizeof s);
    case_defaults(&s.cs);
    s.cs.wall_drag = 0.005;
    s.par.dim = 2;
    s.par.h = 0.013;
    s.par.cfl = 0.2;
    s.par.cv = 0.05;
    assert_int_equal(phys_setup(&s), 0);
    assert_true(s.par.wall_drag == 0.005 && s.par.ph == PH_ALPHA);
    phys_describe(&s, d, sizeof d);
    assert_string_equal(d, "cubic kernel, leapfrog, linear EOS, Monaghan viscosity alpha 0.02, "
                           "no density diffusion, wall drag C_f 0.005, elastic wall reaction x1");
}

/* Runs setup_with(...) with stderr captured into err; returns its rc. */
static int setup_captured(char *err, size_t cap, double nu, int integrator, double cfl) {
    char path[] = "/tmp/spate_test_physics_err_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    fflush(stderr);
    int saved = dup(2);
    dup2(fd, 2);
    int rc = setup_with(0.02, nu, 0, KERN_CUBIC, integrator, CASE_EOS_LINEAR, cfl);
    fflush(stderr);
    dup2(saved, 2);
    close(saved);
    lseek(fd, 0, SEEK_SET);
    ssize_t n = read(fd, err, cap - 1);
    err[n > 0 ? n : 0] = 0;
    close(fd);
    unlink(path);
    return rc;
}

/* the integrators' cfl check warns and goes on; Morris's viscous step below dt_min stops */
static void test_checks(void **st) {
    (void)st;
    char err[2048];
    assert_int_equal(setup_captured(err, sizeof err, 0, CASE_INT_EULER, 0.2), 0);
    if (!strstr(err, "[numerics] integrator = euler: cfl 0.2 is above 0.0375, its measured "
                     "stability limit"))
        fail_msg("expected the cfl warning, got: %s", err);
    assert_int_equal(setup_captured(err, sizeof err, 0, CASE_INT_LEAPFROG, 0.2), 0);
    assert_null(strstr(err, "cfl"));
    /* cv 2 h^2 / nu = 0.05 * 2 * 0.013^2 / 1e4 = 1.69e-9 s, above dt_min 1e-9: runs */
    assert_int_equal(setup_captured(err, sizeof err, 1e4, CASE_INT_LEAPFROG, 0.2), 0);
    /* 1e5: 1.69e-10 s, below */
    assert_int_equal(setup_captured(err, sizeof err, 1e5, CASE_INT_LEAPFROG, 0.2), -1);
    if (!strstr(err, "test.ini: [fluid] nu = 100000: the viscous time step cv 2 h^2 / nu = "
                     "1.69e-10 s is below [numerics] dt_min = 1e-09 s"))
        fail_msg("expected the viscous step error, got: %s", err);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rows),
        cmocka_unit_test(test_words_are_rows),
        cmocka_unit_test(test_case_word_picks_row),
        cmocka_unit_test(test_setup),
        cmocka_unit_test(test_checks),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
