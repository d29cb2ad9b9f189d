#include "cli.h"

#include <errno.h>
#include <getopt.h>
#include <limits.h>
#include <math.h>
#include <omp.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "log.h"

#define CLI_MAX_OPTS 32   /* a stage's options plus --threads, --quiet and --help */
#define CLI_WIDTH 80      /* the texts' lines are at most this long */
#define CLI_LONG_ONLY 0x100 /* getopt values of options without a letter: CLI_LONG_ONLY + index */

/* A stage's options followed by the common ones, whose values land in the table itself. */
typedef struct {
    cli_opt all[CLI_MAX_OPTS];
    size_t n;
    size_t help;  /* index of --help in all[] */
    long threads; /* --threads */
    int quiet;    /* --quiet */
} cli_table;

/* Fills t with spec's options, then --threads (when the stage takes it), --quiet and --help.
 * Options beyond the table's capacity are dropped (a stage has far fewer). */
static void cli_collect(const cli_spec *spec, cli_table *t) {
    memset(t, 0, sizeof *t);
    for (const cli_opt *o = spec->opts; o && o->name && t->n < CLI_MAX_OPTS - 3; o++)
        t->all[t->n++] = *o;
    if (spec->threads)
        t->all[t->n++] = (cli_opt){
            .name = "threads", .arg = "N", .kind = CLI_COUNT, .dest = &t->threads,
            .help = "OpenMP threads (default: OMP_NUM_THREADS or all cores)"};
    t->all[t->n++] = (cli_opt){
        .name = "quiet", .letter = 'q', .kind = CLI_FLAG, .dest = &t->quiet,
        .help = spec->quiet_help ? spec->quiet_help
                                 : "no summary lines (warnings and errors are still printed)"};
    t->help = t->n;
    t->all[t->n++] =
        (cli_opt){.name = "help", .letter = 'h', .kind = CLI_FLAG, .help = "this text"};
}

/* ---- texts ---- */

/* The usage item of one option: "--output FILE", or "--quiet" for a flag. */
static void cli_item(const cli_opt *o, char *buf, size_t cap) {
    snprintf(buf, cap, "--%s%s%s", o->name, o->arg ? " " : "", o->arg ? o->arg : "");
}

/* The usage item of the options from all[i] on that exclude each other (all[i] and every
 * CLI_OR_PREVIOUS one after it), bracketed unless all[i] is required. Returns how many
 * options it took. */
static size_t cli_group(const cli_table *t, size_t i, char *buf, size_t cap) {
    char item[128];
    size_t k = i, len = 0;
    int required = t->all[i].flags & CLI_REQUIRED;
    if (!required) len += snprintf(buf + len, cap - len, "[");
    do {
        cli_item(&t->all[k], item, sizeof item);
        len += snprintf(buf + len, cap - len, "%s%s", k > i ? " | " : "", item);
        k++;
    } while (k < t->n && (t->all[k].flags & CLI_OR_PREVIOUS) && len < cap);
    if (!required && len < cap) snprintf(buf + len, cap - len, "]");
    return k - i;
}

/* Writes word at *col of a line whose continuations start at column indent; a word that would
 * pass the width starts a new line. */
static void cli_put_word(FILE *f, const char *word, size_t len, size_t indent, size_t *col) {
    if (*col > indent && *col + 1 + len > CLI_WIDTH) {
        fprintf(f, "\n%*s", (int)indent, "");
        *col = indent;
    } else if (*col > indent) {
        fputc(' ', f);
        (*col)++;
    }
    fwrite(word, 1, len, f);
    *col += len;
}

/* Writes the len characters of text word by word from column *col, wrapping at the width with
 * continuation lines indented to column indent. */
static void cli_put_wrapped(FILE *f, const char *text, size_t len, size_t indent, size_t *col) {
    const char *end = text + len;
    for (const char *p = text; p < end;) {
        while (p < end && *p == ' ') p++;
        size_t n = 0;
        while (p + n < end && p[n] != ' ') n++;
        if (n) cli_put_word(f, p, n, indent, col);
        p += n;
    }
}

/* Writes the help's paragraphs: each line of text wrapped at the width, its continuation
 * lines indented as far as the line itself (a list item: "  max_depth ..."); an empty line
 * stays empty. */
static void cli_put_about(FILE *f, const char *text) {
    for (const char *line = text; *line;) {
        size_t len = strcspn(line, "\n"), indent = strspn(line, " ");
        if (indent > len) indent = len;
        size_t col = indent;
        fprintf(f, "%*s", (int)indent, "");
        cli_put_wrapped(f, line + indent, len - indent, indent, &col);
        fputc('\n', f);
        line += len;
        if (*line) line++;
    }
}

void cli_print_usage(const cli_spec *spec, FILE *f) {
    cli_table t;
    cli_collect(spec, &t);
    size_t col = (size_t)fprintf(f, "usage: spate-%s ", spec->name), indent = col;
    char group[512];
    for (size_t i = 0; i < t.n;) {
        i += cli_group(&t, i, group, sizeof group);
        cli_put_word(f, group, strlen(group), indent, &col);
    }
    if (spec->args == CLI_CASE) cli_put_word(f, "CASE.ini", 8, indent, &col);
    if (spec->args == CLI_CASE_OPTIONAL) cli_put_word(f, "[CASE.ini]", 10, indent, &col);
    fputc('\n', f);
}

/* The left column of an option's help row: "  -o, --output FILE" or "      --threads N". */
static void cli_row_head(const cli_opt *o, char *buf, size_t cap) {
    char item[128];
    cli_item(o, item, sizeof item);
    if (o->letter) snprintf(buf, cap, "  -%c, %s", o->letter, item);
    else snprintf(buf, cap, "      %s", item);
}

/* The options section: one row per option, the help texts aligned two columns after the
 * widest head. */
static void cli_print_options(const cli_table *t, FILE *f) {
    char head[160];
    size_t width = 0;
    for (size_t i = 0; i < t->n; i++) {
        cli_row_head(&t->all[i], head, sizeof head);
        if (strlen(head) > width) width = strlen(head);
    }
    fprintf(f, "options:\n");
    for (size_t i = 0; i < t->n; i++) {
        cli_row_head(&t->all[i], head, sizeof head);
        fprintf(f, "%-*s", (int)(width + 2), head);
        size_t col = width + 2;
        const char *help = t->all[i].help ? t->all[i].help : "";
        cli_put_wrapped(f, help, strlen(help), width + 2, &col);
        fputc('\n', f);
    }
}

void cli_print_help(const cli_spec *spec, FILE *f) {
    cli_table t;
    cli_collect(spec, &t);
    cli_print_usage(spec, f);
    if (spec->purpose) {
        fputc('\n', f);
        cli_put_about(f, spec->purpose);
    }
    if (spec->about && *spec->about) {
        fputc('\n', f);
        cli_put_about(f, spec->about);
    }
    fputc('\n', f);
    cli_print_options(&t, f);
    fprintf(f, "\nexit status: 0 done, 1 error, 2 bad usage\n");
}

/* ---- errors ---- */

static int cli_vusage_error(const cli_spec *spec, const char *fmt, va_list ap) {
    char msg[512];
    vsnprintf(msg, sizeof msg, fmt, ap);
    log_error("%s", msg);
    cli_print_usage(spec, stderr);
    fprintf(stderr, "try 'spate-%s --help'\n", spec->name);
    return CLI_EXIT_USAGE;
}

int cli_usage_error(const cli_spec *spec, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    int rc = cli_vusage_error(spec, fmt, ap);
    va_end(ap);
    return rc;
}

/* ---- values ---- */

/* An integer >= 1 (the whole of arg, no overflow) into *v: 0, or -1. */
static int cli_read_count(const char *arg, long *v) {
    char *end;
    errno = 0;
    long x = strtol(arg, &end, 10);
    if (end == arg || *end || errno || x < 1) return -1;
    *v = x;
    return 0;
}

/* A finite number > 0 (the whole of arg) into *v: 0, or -1. */
static int cli_read_positive(const char *arg, double *v) {
    char *end;
    double x = strtod(arg, &end);
    if (end == arg || *end || !isfinite(x) || !(x > 0)) return -1;
    *v = x;
    return 0;
}

/* arg as one of the words of a NULL-ended list into *v: 0, or -1. */
static int cli_read_choice(const char *arg, const char *const *choices, const char **v) {
    for (const char *const *c = choices; c && *c; c++)
        if (strcmp(arg, *c) == 0) {
            *v = *c;
            return 0;
        }
    return -1;
}

/* "s, min or h": the words of a NULL-ended list, for messages. */
static void cli_choice_list(const char *const *choices, char *buf, size_t cap) {
    size_t len = 0;
    buf[0] = 0;
    for (size_t i = 0; choices && choices[i] && len < cap; i++) {
        const char *sep = i == 0 ? "" : choices[i + 1] ? ", " : " or ";
        len += snprintf(buf + len, cap - len, "%s%s", sep, choices[i]);
    }
}

/* Stores arg as option o's value. 0, or the usage error's exit status after its message. */
static int cli_store(const cli_spec *spec, const cli_opt *o, const char *arg) {
    char what[256];
    switch (o->kind) {
    case CLI_STRING:
        if (!*arg) return cli_usage_error(spec, "--%s: empty name", o->name);
        *(const char **)o->dest = arg;
        return 0;
    case CLI_FLAG:
        if (o->dest) *(int *)o->dest = 1;
        return 0;
    case CLI_COUNT:
        if (cli_read_count(arg, o->dest) == 0) return 0;
        return cli_usage_error(spec, "--%s: expected a positive integer, got '%s'", o->name, arg);
    case CLI_POSITIVE:
        if (cli_read_positive(arg, o->dest) == 0) return 0;
        return cli_usage_error(spec, "--%s: expected %s, got '%s'", o->name,
                               o->expect ? o->expect : "a number > 0", arg);
    case CLI_CHOICE:
        if (cli_read_choice(arg, o->choices, o->dest) == 0) return 0;
        cli_choice_list(o->choices, what, sizeof what);
        return cli_usage_error(spec, "--%s: expected %s, got '%s'", o->name, what, arg);
    case CLI_CALL:
        what[0] = 0;
        if (o->call(arg, o->dest, what, sizeof what) == 0) return 0;
        return cli_usage_error(spec, "--%s '%s': %s", o->name, arg, what);
    }
    return 0;
}

/* ---- getopt ---- */

/* The getopt value of all[i]: its letter, or CLI_LONG_ONLY + i. */
static int cli_val(const cli_table *t, size_t i) {
    return t->all[i].letter ? t->all[i].letter : CLI_LONG_ONLY + (int)i;
}

/* The index in all[] of the option with getopt value val, or -1. */
static long cli_index(const cli_table *t, int val) {
    for (size_t i = 0; i < t->n; i++)
        if (cli_val(t, i) == val) return (long)i;
    return -1;
}

/* getopt_long's tables for t: lo (ended by a zero entry) and the short option string, which
 * starts with ':' so that a missing value is told from an unknown option. */
static void cli_getopt_tables(const cli_table *t, struct option *lo, char *shorts) {
    size_t k = 0;
    shorts[k++] = ':';
    for (size_t i = 0; i < t->n; i++) {
        const cli_opt *o = &t->all[i];
        int has_arg = o->kind == CLI_FLAG ? no_argument : required_argument;
        lo[i] = (struct option){o->name, has_arg, NULL, cli_val(t, i)};
        if (!o->letter) continue;
        shorts[k++] = o->letter;
        if (has_arg == required_argument) shorts[k++] = ':';
    }
    lo[t->n] = (struct option){0};
    shorts[k] = 0;
}

/* How option all[i] was written in the argument word: "--name" when the word is a long
 * option, else "-l". */
static void cli_spelling(const cli_table *t, size_t i, const char *word, char *buf, size_t cap) {
    if (strncmp(word, "--", 2) == 0 || !t->all[i].letter)
        snprintf(buf, cap, "--%s", t->all[i].name);
    else
        snprintf(buf, cap, "-%c", t->all[i].letter);
}

/* The message for a long word that matched no option: ambiguous when it is the prefix of more
 * than one (the candidates listed), unknown otherwise. */
static int cli_unknown_long(const cli_spec *spec, const cli_table *t, const char *word) {
    size_t len = strcspn(word + 2, "="), found = 0, used = 0;
    char names[512] = "";
    for (size_t i = 0; i < t->n && used < sizeof names; i++) {
        if (strncmp(t->all[i].name, word + 2, len) != 0) continue;
        used += snprintf(names + used, sizeof names - used, "%s--%s", found ? ", " : "",
                         t->all[i].name);
        found++;
    }
    if (found > 1)
        return cli_usage_error(spec, "ambiguous option '%.*s' (%s)", (int)len + 2, word, names);
    return cli_usage_error(spec, "unknown option '%s'", word);
}

/* getopt_long answered '?' for the word argv[optind - 1] or the short option optopt: an
 * unknown long option (optopt 0), a flag given a value (optopt is its value), or an unknown
 * letter. Prints the message; returns CLI_EXIT_USAGE. */
static int cli_bad_option(const cli_spec *spec, const cli_table *t, char **argv) {
    if (!optopt) return cli_unknown_long(spec, t, argv[optind - 1]);
    long i = cli_index(t, optopt);
    if (i >= 0) return cli_usage_error(spec, "option '--%s' takes no value", t->all[i].name);
    return cli_usage_error(spec, "unknown option '-%c'", optopt);
}

/* getopt_long answered ':': option optopt, the last word, has no value. */
static int cli_missing_value(const cli_spec *spec, const cli_table *t, char **argv) {
    char name[128] = "?";
    long i = cli_index(t, optopt);
    if (i >= 0) cli_spelling(t, (size_t)i, argv[optind - 1], name, sizeof name);
    return cli_usage_error(spec, "option needs a value: '%s'", name);
}

/* Reads the options of argv into their dests; seen[i] = 1 for each option given. CLI_RUN, or
 * the exit status after --help or a usage error. */
static int cli_read_options(const cli_spec *spec, cli_table *t, int argc, char **argv,
                            unsigned char *seen) {
    struct option lo[CLI_MAX_OPTS + 1];
    char shorts[2 * CLI_MAX_OPTS + 2];
    cli_getopt_tables(t, lo, shorts);
    optind = 0; /* glibc: a full restart, also of a previous parse */
    opterr = 0;
    int val;
    while ((val = getopt_long(argc, argv, shorts, lo, NULL)) != -1) {
        if (val == '?') return cli_bad_option(spec, t, argv);
        if (val == ':') return cli_missing_value(spec, t, argv);
        long i = cli_index(t, val);
        if (i < 0) continue;
        if ((size_t)i == t->help) {
            cli_print_help(spec, stdout);
            return CLI_EXIT_DONE;
        }
        int rc = cli_store(spec, &t->all[i], optarg);
        if (rc) return rc;
        seen[i] = 1;
    }
    return CLI_RUN;
}

/* The checks once every option is read: excluding options, required ones, --threads in the
 * range of an int. CLI_RUN or CLI_EXIT_USAGE. */
static int cli_check_options(const cli_spec *spec, const cli_table *t, const unsigned char *seen) {
    for (size_t i = 1; i < t->n; i++)
        if ((t->all[i].flags & CLI_OR_PREVIOUS) && seen[i] && seen[i - 1])
            return cli_usage_error(spec, "give --%s or --%s, not both", t->all[i - 1].name,
                                   t->all[i].name);
    for (size_t i = 0; i < t->n; i++)
        if ((t->all[i].flags & CLI_REQUIRED) && !seen[i])
            return cli_usage_error(spec, "--%s%s%s is required", t->all[i].name,
                                   t->all[i].arg ? " " : "", t->all[i].arg ? t->all[i].arg : "");
    if (t->threads > INT_MAX)
        return cli_usage_error(spec, "--threads: expected a positive integer, got '%ld'",
                               t->threads);
    return CLI_RUN;
}

/* The positional arguments argv[first..argc): the case file, when the stage takes one, and
 * nothing else. CLI_RUN or CLI_EXIT_USAGE. */
static int cli_read_case(const cli_spec *spec, int argc, char **argv, int first, cli_args *out) {
    int n = argc - first, allowed = spec->args == CLI_NO_CASE ? 0 : 1;
    if (n == 0 && spec->args == CLI_CASE) return cli_usage_error(spec, "no case file given");
    if (n > allowed)
        return cli_usage_error(spec, "unexpected argument '%s'", argv[first + allowed]);
    out->case_path = n ? argv[first] : NULL;
    return CLI_RUN;
}

int cli_parse(const cli_spec *spec, int argc, char **argv, cli_args *out) {
    log_init(spec->name);
    memset(out, 0, sizeof *out);
    cli_table t;
    cli_collect(spec, &t);
    unsigned char seen[CLI_MAX_OPTS] = {0};
    int rc = cli_read_options(spec, &t, argc, argv, seen);
    if (rc == CLI_RUN) rc = cli_check_options(spec, &t, seen);
    if (rc == CLI_RUN) rc = cli_read_case(spec, argc, argv, optind, out);
    if (rc != CLI_RUN) return rc;
    if (t.quiet) log_set_quiet(1);
    if (t.threads) omp_set_num_threads((int)t.threads);
    out->threads = (int)t.threads;
    return CLI_RUN;
}

case_t *cli_case_load(const char *case_path) {
    case_t *c = malloc(sizeof *c);
    if (!c) {
        log_error("out of memory");
        return NULL;
    }
    if (case_load(case_path, c) != 0) {
        free(c);
        return NULL;
    }
    return c;
}
