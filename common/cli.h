/* cli: the command line of every spate stage.
 *
 * A stage describes its command line once, in a cli_spec: its name, a one-line purpose, the
 * paragraphs of its --help, whether it takes the case file, whether it takes --threads, and a
 * table of its own options. cli_parse() reads argv against that table and generates, from the
 * same table, both texts a user sees:
 *
 *   the full help (--help or -h, on stdout, exit 0):
 *     usage: spate-dem [--output FILE] [--quiet] [--help] CASE.ini
 *
 *     <purpose>
 *
 *     <about paragraphs>
 *
 *     options:
 *       -o, --output FILE  terrain file to write (default terrain.h5)
 *       -q, --quiet        no summary lines (warnings and errors are still printed)
 *       -h, --help         this text
 *
 *     exit status: 0 done, 1 error, 2 bad usage
 *
 *   the short usage after bad usage (on stderr, exit 2), below a one-line error naming the
 *   option or argument:
 *     spate-dem: error: option needs a value: '--output'
 *     usage: spate-dem [--output FILE] [--quiet] [--help] CASE.ini
 *     try 'spate-dem --help'
 *
 * Every stage has --quiet/-q (log_set_quiet) and --help/-h; a stage with spec.threads also has
 * --threads N (omp_set_num_threads). The letters 'q' and 'h' are therefore not free for a
 * stage's own options. Long options may be abbreviated to any unambiguous prefix, written
 * --name=value or --name value, and mixed with the positional argument in any order
 * (getopt_long). Exit status of every stage: 0 done, 1 error, 2 bad usage. */
#ifndef SPATE_CLI_H
#define SPATE_CLI_H

#include <stddef.h>
#include <stdio.h>

#include "case.h"

enum cli_exit { CLI_EXIT_DONE = 0, CLI_EXIT_ERROR = 1, CLI_EXIT_USAGE = 2 };

/* cli_parse()'s answer when the stage should go on and run (not an exit status) */
#define CLI_RUN (-1)

/* What an option's value is, and where it goes (dest):
 *   CLI_STRING    a name (file, folder): const char **dest = the argument; empty is refused
 *   CLI_FLAG      no value: int *dest = 1
 *   CLI_COUNT     an integer >= 1: long *dest
 *   CLI_POSITIVE  a finite number > 0: double *dest; `expect` says what in the error message
 *                 ("a depth > 0 (m)"; default "a number > 0")
 *   CLI_CHOICE    one word of the NULL-ended list `choices`: const char **dest
 *   CLI_CALL      anything: call(arg, dest, err, cap) stores it and returns 0, or returns -1
 *                 with the reason in err (the error reads "--name 'arg': reason") */
enum cli_kind { CLI_STRING, CLI_FLAG, CLI_COUNT, CLI_POSITIVE, CLI_CHOICE, CLI_CALL };

/* flags of an option */
#define CLI_REQUIRED 1   /* must be given: shown without brackets in the usage line */
#define CLI_OR_PREVIOUS 2 /* excludes the option before it: [--scene FILE | --terrain FILE] */

typedef struct {
    const char *name;   /* long name without the dashes: "output" */
    char letter;        /* short option letter, 0 for none */
    const char *arg;    /* the value's name in the texts ("FILE"), NULL for CLI_FLAG */
    const char *help;   /* its help, one line of text: wrapped at 80 columns */
    enum cli_kind kind;
    void *dest;
    int flags;                  /* CLI_REQUIRED, CLI_OR_PREVIOUS */
    const char *expect;         /* CLI_POSITIVE */
    const char *const *choices; /* CLI_CHOICE */
    int (*call)(const char *arg, void *dest, char *err, size_t cap); /* CLI_CALL */
} cli_opt;

/* the positional argument */
enum cli_case { CLI_NO_CASE, CLI_CASE, CLI_CASE_OPTIONAL };

typedef struct {
    const char *name;       /* "dem": the program is spate-dem, messages say "spate-dem: " */
    const char *purpose;    /* one line, the first of the help after the usage */
    const char *about;      /* the help's text, NULL for none: one paragraph or list item per
                               line, wrapped by the library; indent a list item with spaces */
    enum cli_case args;     /* CASE.ini required, optional, or not taken */
    int threads;            /* 1: the stage takes --threads N */
    const char *quiet_help; /* --quiet's help; NULL: no summary lines (warnings and errors ...) */
    const cli_opt *opts;    /* the stage's own options, in usage order, ended by {0} */
} cli_spec;

typedef struct {
    const char *case_path; /* the CASE.ini argument; NULL when not given */
    int threads;           /* --threads N; 0 when not given */
} cli_args;

/* Starts the log as spate-<name> and parses argv against spec. Stores each option's value into
 * its dest as it comes (an option given twice: the last wins), sets the log quiet on --quiet
 * and the OpenMP thread count on --threads, and fills *out. Returns CLI_RUN when the stage
 * should run; otherwise the exit status main() returns: CLI_EXIT_DONE after printing the help
 * on stdout for --help, CLI_EXIT_USAGE after printing one error line and the short usage on
 * stderr (unknown or ambiguous option, a value missing, given to a flag, empty or not of its
 * kind, a required option missing, two excluding options, the case file missing, an extra
 * argument). Values not yet parsed when an error is found are left as they were. May be called
 * more than once in a process (getopt is restarted each time). */
int cli_parse(const cli_spec *spec, int argc, char **argv, cli_args *out);

/* For the checks a stage makes itself after cli_parse() (two options naming the same file):
 * prints "spate-<name>: error: <message>" and the short usage on stderr, and returns
 * CLI_EXIT_USAGE for main() to return. */
int cli_usage_error(const cli_spec *spec, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

/* Allocates the case and loads the CASE.ini argument into it (case_load): the case, for the
 * stage to free(), or NULL after log_error. */
case_t *cli_case_load(const char *case_path);

/* Writes the full help of spec to f (what --help prints). */
void cli_print_help(const cli_spec *spec, FILE *f);

/* Writes the usage line of spec to f, wrapped at 80 columns: every option of the stage in
 * table order, then --threads N, --quiet, --help and the positional argument. */
void cli_print_usage(const cli_spec *spec, FILE *f);

#endif
