/* Unit tests for common/cli.c: values of every kind stored (long, short, --name=value, an
 * abbreviation, options after the case file), --help, --quiet and --threads, every class of bad
 * usage with its one-line message and the short usage (exit 2, nothing on stdout), the case
 * file required, optional or not taken, required and excluding options, and the layout of the
 * generated texts. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "log.h"

static char outbuf[8192], errbuf[8192];

/* the values of the test stage's options */
static const char *v_output, *v_scene, *v_terrain, *v_unit;
static int v_flag;
static long v_steps;
static double v_depth;
static int v_list_calls;

static void reset_values(void) {
    v_output = "default.h5";
    v_scene = v_terrain = NULL;
    v_unit = "s";
    v_flag = 0;
    v_steps = 0;
    v_depth = 0;
    v_list_calls = 0;
}

/* CLI_CALL: accepts "a,b", refuses anything else */
static int parse_list(const char *arg, void *dest, char *err, size_t cap) {
    (void)dest;
    v_list_calls++;
    if (strcmp(arg, "a,b") == 0) return 0;
    snprintf(err, cap, "item 1: not a list");
    return -1;
}

static const char *const units[] = {"s", "min", "h", NULL};

static const cli_opt test_opts[] = {
    {.name = "output", .letter = 'o', .arg = "FILE", .kind = CLI_STRING, .dest = &v_output,
     .help = "file to write (default default.h5)"},
    {.name = "scene", .letter = 's', .arg = "FILE", .kind = CLI_STRING, .dest = &v_scene,
     .help = "scene to read"},
    {.name = "terrain", .letter = 't', .arg = "FILE", .kind = CLI_STRING, .dest = &v_terrain,
     .flags = CLI_OR_PREVIOUS, .help = "terrain to read instead"},
    {.name = "no-png", .letter = 'n', .kind = CLI_FLAG, .dest = &v_flag, .help = "no PNG"},
    {.name = "steps", .arg = "N", .kind = CLI_COUNT, .dest = &v_steps, .help = "step count"},
    {.name = "depth", .letter = 'd', .arg = "M", .kind = CLI_POSITIVE, .dest = &v_depth,
     .expect = "a depth > 0 (m)", .help = "a depth"},
    {.name = "unit", .letter = 'u', .arg = "U", .kind = CLI_CHOICE, .dest = &v_unit,
     .choices = units, .help = "time unit"},
    {.name = "list", .arg = "A,B", .kind = CLI_CALL, .call = parse_list, .help = "a list"},
    {0},
};

static cli_spec spec_of(enum cli_case args, int threads) {
    return (cli_spec){.name = "test", .purpose = "Tests the command line.",
                      .about = "A paragraph long enough to be wrapped by the library at the width "
                               "of eighty columns, with more words after the break.\n"
                               "  an indented item whose continuation lines keep the indent of "
                               "the item itself when they wrap",
                      .args = args, .threads = threads, .opts = test_opts};
}

/* Parses the words of `line` (split at spaces) with spec, stdout and stderr captured into
 * outbuf and errbuf. Returns cli_parse's answer. */
static int parse(const cli_spec *spec, const char *line, cli_args *a) {
    static char words[1024];
    char *argv[64];
    int argc = 0;
    snprintf(words, sizeof words, "spate-test %s", line);
    for (char *w = strtok(words, " "); w && argc < 63; w = strtok(NULL, " ")) argv[argc++] = w;
    argv[argc] = NULL;
    fflush(stdout);
    fflush(stderr);
    int saved_out = dup(1), saved_err = dup(2);
    FILE *o = tmpfile(), *e = tmpfile();
    assert_non_null(o);
    assert_non_null(e);
    dup2(fileno(o), 1);
    dup2(fileno(e), 2);
    int rc = cli_parse(spec, argc, argv, a);
    fflush(stdout);
    fflush(stderr);
    dup2(saved_out, 1);
    dup2(saved_err, 2);
    close(saved_out);
    close(saved_err);
    rewind(o);
    rewind(e);
    outbuf[fread(outbuf, 1, sizeof outbuf - 1, o)] = 0;
    errbuf[fread(errbuf, 1, sizeof errbuf - 1, e)] = 0;
    fclose(o);
    fclose(e);
    log_set_quiet(0);
    return rc;
}

/* The line must be bad usage: exit 2, nothing on stdout, `what` in the one error line, then
 * the short usage and the hint. */
static void expect_usage_error(const cli_spec *spec, const char *line, const char *what) {
    cli_args a;
    reset_values();
    int rc = parse(spec, line, &a);
    if (rc != CLI_EXIT_USAGE) fail_msg("'%s': rc %d, expected 2; stderr: %s", line, rc, errbuf);
    if (outbuf[0]) fail_msg("'%s': printed on stdout: %s", line, outbuf);
    if (strncmp(errbuf, "spate-test: error: ", 19) != 0 || !strstr(errbuf, what))
        fail_msg("'%s': expected an error with '%s', got: %s", line, what, errbuf);
    const char *usage = strchr(errbuf, '\n');
    if (!usage || strncmp(usage + 1, "usage: spate-test ", 18) != 0)
        fail_msg("'%s': no usage line after the error: %s", line, errbuf);
    if (!strstr(errbuf, "\ntry 'spate-test --help'\n"))
        fail_msg("'%s': no hint after the usage: %s", line, errbuf);
}

static int group_setup(void **state) {
    (void)state;
    log_init("test");
    return 0;
}

static void test_values(void **state) {
    (void)state;
    cli_spec spec = spec_of(CLI_CASE, 0);
    cli_args a;
    reset_values();
    assert_int_equal(parse(&spec, "--output out.h5 -n --steps=12 -d 0.25 --unit min "
                                  "--list a,b case.ini --scene s.h5",
                           &a),
                     CLI_RUN);
    assert_string_equal(a.case_path, "case.ini");
    assert_string_equal(v_output, "out.h5");
    assert_string_equal(v_scene, "s.h5");
    assert_null(v_terrain);
    assert_int_equal(v_flag, 1);
    assert_int_equal(v_steps, 12);
    assert_true(fabs(v_depth - 0.25) < 1e-15);
    assert_string_equal(v_unit, "min");
    assert_int_equal(v_list_calls, 1);
    assert_int_equal(a.threads, 0);
    assert_string_equal(outbuf, "");
    assert_string_equal(errbuf, "");
}

static void test_short_abbreviated_and_last_wins(void **state) {
    (void)state;
    cli_spec spec = spec_of(CLI_CASE, 0);
    cli_args a;
    reset_values();
    assert_int_equal(parse(&spec, "-oa.h5 --out=b.h5 --ste 3 -nq x.ini", &a), CLI_RUN);
    assert_string_equal(v_output, "b.h5");
    assert_int_equal(v_steps, 3);
    assert_int_equal(v_flag, 1);
    /* the defaults stay when an option is not given */
    reset_values();
    assert_int_equal(parse(&spec, "x.ini", &a), CLI_RUN);
    assert_string_equal(v_output, "default.h5");
    assert_string_equal(v_unit, "s");
}

static void test_help(void **state) {
    (void)state;
    cli_spec spec = spec_of(CLI_CASE, 1);
    cli_args a;
    reset_values();
    /* --help wins over a missing case file and stops before later options */
    assert_int_equal(parse(&spec, "--help --bogus", &a), CLI_EXIT_DONE);
    assert_string_equal(errbuf, "");
    assert_memory_equal(outbuf, "usage: spate-test ", 18);
    const char *rows[] = {"  -o, --output FILE", "      --steps N", "  -n, --no-png ",
                          "      --threads N", "  -q, --quiet ", "  -h, --help ",
                          "\nTests the command line.\n", "\noptions:\n",
                          "\nexit status: 0 done, 1 error, 2 bad usage\n",
                          "\n  an indented item", "[--scene FILE | --terrain FILE]"};
    for (size_t i = 0; i < sizeof rows / sizeof *rows; i++)
        if (!strstr(outbuf, rows[i])) fail_msg("help lacks '%s':\n%s", rows[i], outbuf);
    assert_int_equal(parse(&spec, "-h", &a), CLI_EXIT_DONE);
}

/* Every line of a text at most 80 columns; the usage lines' continuations indented under the
 * first option; the about item's continuation under the item. */
static void test_layout(void **state) {
    (void)state;
    cli_spec spec = spec_of(CLI_CASE_OPTIONAL, 1);
    cli_args a;
    parse(&spec, "--help", &a);
    int lines = 0;
    for (char *l = strtok(outbuf, "\n"); l; l = strtok(NULL, "\n"), lines++) {
        if (strlen(l) > 80) fail_msg("line of %zu columns: %s", strlen(l), l);
        if (lines > 0 && lines < 3 && l[0] == ' ' && strspn(l, " ") != strlen("usage: spate-test "))
            fail_msg("usage continuation not under the first option: '%s'", l);
    }
    assert_true(lines > 12);
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    cli_print_usage(&spec, f);
    fclose(f);
    assert_non_null(strstr(buf, " [--list A,B] [--threads N]"));
    assert_non_null(strstr(buf, "[--quiet] [--help] [CASE.ini]\n"));
    assert_non_null(strstr(buf, "\n                  ")); /* wrapped, aligned */
    free(buf);
}

static void test_quiet(void **state) {
    (void)state;
    cli_spec spec = spec_of(CLI_NO_CASE, 0);
    cli_args a;
    reset_values();
    assert_int_equal(parse(&spec, "--quiet", &a), CLI_RUN);
    /* parse() sets the log back to loud: check the effect inside one capture */
    fflush(stdout);
    int saved = dup(1);
    FILE *o = tmpfile();
    dup2(fileno(o), 1);
    char *argv[] = {"spate-test", "-q", NULL};
    cli_parse(&spec, 2, argv, &a);
    log_info("hidden");
    log_set_quiet(0);
    log_info("shown");
    fflush(stdout);
    dup2(saved, 1);
    close(saved);
    rewind(o);
    outbuf[fread(outbuf, 1, sizeof outbuf - 1, o)] = 0;
    fclose(o);
    assert_null(strstr(outbuf, "hidden"));
    assert_non_null(strstr(outbuf, "spate-test: shown"));
}

static void test_threads(void **state) {
    (void)state;
    cli_spec spec = spec_of(CLI_CASE, 1);
    cli_args a;
    int before = omp_get_max_threads();
    reset_values();
    assert_int_equal(parse(&spec, "--threads 3 x.ini", &a), CLI_RUN);
    assert_int_equal(a.threads, 3);
    assert_int_equal(omp_get_max_threads(), 3);
    omp_set_num_threads(before);
    expect_usage_error(&spec, "--threads abc x.ini",
                       "--threads: expected a positive integer, got 'abc'");
    expect_usage_error(&spec, "--threads 0 x.ini", "got '0'");
    expect_usage_error(&spec, "--threads -3 x.ini", "got '-3'");
    expect_usage_error(&spec, "--threads 2x x.ini", "got '2x'");
    expect_usage_error(&spec, "--threads 99999999999 x.ini", "--threads: expected a positive");
    expect_usage_error(&spec, "--threads", "option needs a value: '--threads'");
    /* a stage without --threads does not take it */
    cli_spec plain = spec_of(CLI_CASE, 0);
    expect_usage_error(&plain, "--threads 2 x.ini", "unknown option '--threads'");
}

static void test_bad_options(void **state) {
    (void)state;
    cli_spec spec = spec_of(CLI_CASE, 1);
    expect_usage_error(&spec, "--bogus x.ini", "unknown option '--bogus'");
    expect_usage_error(&spec, "--bogus=1 x.ini", "unknown option '--bogus=1'");
    expect_usage_error(&spec, "-Z x.ini", "unknown option '-Z'");
    expect_usage_error(&spec, "-nZ x.ini", "unknown option '-Z'");
    expect_usage_error(&spec, "--t x x.ini", "ambiguous option '--t' (--terrain, --threads)");
    expect_usage_error(&spec, "x.ini --output", "option needs a value: '--output'");
    expect_usage_error(&spec, "x.ini --outp", "option needs a value: '--output'");
    expect_usage_error(&spec, "x.ini -o", "option needs a value: '-o'");
    expect_usage_error(&spec, "--no-png=1 x.ini", "option '--no-png' takes no value");
    expect_usage_error(&spec, "--quiet=yes x.ini", "option '--quiet' takes no value");
    expect_usage_error(&spec, "--help=1", "option '--help' takes no value");
}

static void test_bad_values(void **state) {
    (void)state;
    cli_spec spec = spec_of(CLI_CASE, 0);
    expect_usage_error(&spec, "--output= x.ini", "--output: empty name");
    expect_usage_error(&spec, "--steps 0 x.ini", "--steps: expected a positive integer, got '0'");
    expect_usage_error(&spec, "--steps 1.5 x.ini", "got '1.5'");
    expect_usage_error(&spec, "--steps 99999999999999999999 x.ini", "got '99999999999999999999'");
    expect_usage_error(&spec, "--depth 0 x.ini", "--depth: expected a depth > 0 (m), got '0'");
    expect_usage_error(&spec, "-d -1 x.ini", "got '-1'");
    expect_usage_error(&spec, "-d nan x.ini", "got 'nan'");
    expect_usage_error(&spec, "-d inf x.ini", "got 'inf'");
    expect_usage_error(&spec, "-d 1m x.ini", "got '1m'");
    expect_usage_error(&spec, "--unit days x.ini", "--unit: expected s, min or h, got 'days'");
    expect_usage_error(&spec, "--list x x.ini", "--list 'x': item 1: not a list");
    /* a value already stored stays; a later one is not read */
    reset_values();
    cli_args a;
    assert_int_equal(parse(&spec, "--steps 4 --depth 0 --output late.h5 x.ini", &a),
                     CLI_EXIT_USAGE);
    assert_int_equal(v_steps, 4);
    assert_string_equal(v_output, "default.h5");
}

static void test_case_file(void **state) {
    (void)state;
    cli_args a;
    cli_spec req = spec_of(CLI_CASE, 0), opt = spec_of(CLI_CASE_OPTIONAL, 0),
             none = spec_of(CLI_NO_CASE, 0);
    expect_usage_error(&req, "", "no case file given");
    expect_usage_error(&req, "--no-png", "no case file given");
    expect_usage_error(&req, "a.ini b.ini", "unexpected argument 'b.ini'");
    expect_usage_error(&opt, "a.ini b.ini", "unexpected argument 'b.ini'");
    expect_usage_error(&none, "a.ini", "unexpected argument 'a.ini'");
    reset_values();
    assert_int_equal(parse(&opt, "-n", &a), CLI_RUN);
    assert_null(a.case_path);
    assert_int_equal(parse(&opt, "a.ini", &a), CLI_RUN);
    assert_string_equal(a.case_path, "a.ini");
    assert_int_equal(parse(&none, "", &a), CLI_RUN);
    assert_null(a.case_path);
    /* "--" ends the options: a case file may start with a dash */
    assert_int_equal(parse(&req, "-- -odd.ini", &a), CLI_RUN);
    assert_string_equal(a.case_path, "-odd.ini");
}

static void test_required_and_excluding(void **state) {
    (void)state;
    cli_spec spec = spec_of(CLI_CASE, 0);
    expect_usage_error(&spec, "--scene a.h5 --terrain b.h5 x.ini",
                       "give --scene or --terrain, not both");
    cli_opt opts[] = {
        {.name = "points", .letter = 'p', .arg = "FILE", .kind = CLI_STRING, .dest = &v_output,
         .flags = CLI_REQUIRED, .help = "points (required)"},
        {0},
    };
    cli_spec req = {.name = "test", .purpose = "p", .args = CLI_NO_CASE, .opts = opts};
    expect_usage_error(&req, "", "--points FILE is required");
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    cli_print_usage(&req, f);
    fclose(f);
    assert_string_equal(buf, "usage: spate-test --points FILE [--quiet] [--help]\n");
    free(buf);
    cli_args a;
    reset_values();
    assert_int_equal(parse(&req, "-p p.geojson", &a), CLI_RUN);
    assert_string_equal(v_output, "p.geojson");
}

static void test_stage_check(void **state) {
    (void)state;
    cli_spec spec = spec_of(CLI_CASE, 0);
    fflush(stderr);
    int saved = dup(2);
    FILE *e = tmpfile();
    dup2(fileno(e), 2);
    log_init("test");
    int rc = cli_usage_error(&spec, "--%s and --%s name the same file '%s'", "a", "b", "x.h5");
    fflush(stderr);
    dup2(saved, 2);
    close(saved);
    rewind(e);
    errbuf[fread(errbuf, 1, sizeof errbuf - 1, e)] = 0;
    fclose(e);
    assert_int_equal(rc, CLI_EXIT_USAGE);
    const char *want = "spate-test: error: --a and --b name the same file 'x.h5'\nusage: ";
    if (strncmp(errbuf, want, strlen(want)) != 0) fail_msg("got: %s", errbuf);
    assert_non_null(strstr(errbuf, "\ntry 'spate-test --help'\n"));
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_values),
        cmocka_unit_test(test_short_abbreviated_and_last_wins),
        cmocka_unit_test(test_help),
        cmocka_unit_test(test_layout),
        cmocka_unit_test(test_quiet),
        cmocka_unit_test(test_threads),
        cmocka_unit_test(test_bad_options),
        cmocka_unit_test(test_bad_values),
        cmocka_unit_test(test_case_file),
        cmocka_unit_test(test_required_and_excluding),
        cmocka_unit_test(test_stage_check),
    };
    return cmocka_run_group_tests(tests, group_setup, NULL);
}
