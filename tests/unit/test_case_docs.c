/* Unit test: docs/case-file.md states every key of the parser's key tables (case_key_info_at)
 * in its section's table, with the same default and range, and no key the tables lack. Run from
 * the repository root (tests/run.sh does). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "case.h"

#define DOCS "docs/case-file.md"
#define MAX_ROWS 256
#define CELL_MAX 512

/* One key row of the docs: its section (from the heading above the table) and its cells. */
typedef struct {
    char section[64], key[CELL_MAX], def[CELL_MAX], range[CELL_MAX];
    int line, seen;
} doc_row;

static doc_row rows[MAX_ROWS];
static int nrows;

/* Copies s[0..n) into out without backticks and surrounding blanks, "\|" read as "|". */
static void clean_cell(const char *s, size_t n, char *out, size_t cap) {
    size_t k = 0;
    for (size_t i = 0; i < n && k + 1 < cap; i++) {
        if (s[i] == '`') continue;
        if (s[i] == '\\' && i + 1 < n && s[i + 1] == '|') i++;
        out[k++] = s[i];
    }
    out[k] = 0;
    while (k > 0 && isspace((unsigned char)out[k - 1])) out[--k] = 0;
    size_t lead = strspn(out, " \t");
    memmove(out, out + lead, strlen(out + lead) + 1);
}

/* Splits a table line "| a | b | ... |" into up to max cleaned cells; returns the count. */
static int split_cells(const char *line, char cells[][CELL_MAX], int max) {
    const char *p = strchr(line, '|');
    int n = 0;
    while (p && n < max) {
        const char *q = p + 1;
        while (*q && !(*q == '|' && q[-1] != '\\')) q++;
        if (!*q) break;
        clean_cell(p + 1, (size_t)(q - p - 1), cells[n++], CELL_MAX);
        p = q;
    }
    return n;
}

/* The section a heading names: the first "`[name]`" or "`[name:NAME]`" in it, else "". */
static void heading_section(const char *line, char *out, size_t cap) {
    out[0] = 0;
    const char *p = strstr(line, "`[");
    if (!p) return;
    p += 2;
    size_t n = strcspn(p, ":]");
    if (n >= cap) n = cap - 1;
    memcpy(out, p, n);
    out[n] = 0;
}

/* Reads the key rows of every table in the docs into rows[]. */
static void read_docs(void) {
    FILE *f = fopen(DOCS, "r");
    if (!f) fail_msg("cannot open %s (run from the repository root)", DOCS);
    char line[4096], section[64] = "";
    int lineno = 0, fence = 0;
    nrows = 0;
    while (fgets(line, sizeof line, f)) {
        lineno++;
        if (strncmp(line, "```", 3) == 0) fence = !fence;
        if (fence) continue;
        if (line[0] == '#') heading_section(line, section, sizeof section);
        if (strncmp(line, "| key ", 6) == 0) {
            char cells[6][CELL_MAX];
            int n = split_cells(line, cells, 6);
            if (n != 5 || strcmp(cells[1], "type") || strcmp(cells[2], "default") ||
                strcmp(cells[3], "range") || strcmp(cells[4], "meaning"))
                fail_msg("%s:%d: a key table's header is | key | type | default | range | meaning |",
                         DOCS, lineno);
        }
        if (strncmp(line, "| `", 3) != 0) continue;
        char cells[6][CELL_MAX];
        if (split_cells(line, cells, 6) != 5) fail_msg("%s:%d: expected 5 cells", DOCS, lineno);
        if (!section[0]) fail_msg("%s:%d: a key row under a heading without `[section]`", DOCS, lineno);
        if (nrows >= MAX_ROWS) fail_msg("more than %d key rows", MAX_ROWS);
        doc_row *r = &rows[nrows++];
        snprintf(r->section, sizeof r->section, "%s", section);
        snprintf(r->key, sizeof r->key, "%s", cells[0]);
        snprintf(r->def, sizeof r->def, "%s", cells[2]);
        snprintf(r->range, sizeof r->range, "%s", cells[3]);
        r->line = lineno;
        r->seen = 0;
    }
    fclose(f);
}

static doc_row *find_row(const char *section, const char *key) {
    for (int i = 0; i < nrows; i++)
        if (strcmp(rows[i].section, section) == 0 && strcmp(rows[i].key, key) == 0) return &rows[i];
    return NULL;
}

/* every table key is in the docs, once, with the same default and range */
static void test_docs_state_every_key(void **state) {
    (void)state;
    read_docs();
    assert_true(nrows > 0);
    case_key_info k;
    int n = 0;
    for (int i = 0; case_key_info_at(i, &k) == 0; i++, n++) {
        doc_row *r = find_row(k.section, k.key);
        if (!r) fail_msg("%s: no row for [%s] %s", DOCS, k.section, k.key);
        if (r->seen) fail_msg("%s:%d: [%s] %s listed twice", DOCS, r->line, k.section, k.key);
        r->seen = 1;
        if (strcmp(r->def, k.def) != 0)
            fail_msg("%s:%d: [%s] %s: default '%s', the table says '%s'", DOCS, r->line, k.section,
                     k.key, r->def, k.def);
        if (strcmp(r->range, k.range) != 0)
            fail_msg("%s:%d: [%s] %s: range '%s', the table says '%s'", DOCS, r->line, k.section,
                     k.key, r->range, k.range);
        assert_non_null(k.type);
        assert_true(k.meaning && k.meaning[0]);
    }
    assert_true(n > 50);
    for (int i = 0; i < nrows; i++)
        if (!rows[i].seen)
            fail_msg("%s:%d: [%s] %s is not a key of the parser", DOCS, rows[i].line,
                     rows[i].section, rows[i].key);
}

/* the iterator's rows: in range, then -1 */
static void test_key_info_bounds(void **state) {
    (void)state;
    case_key_info k;
    assert_int_equal(case_key_info_at(-1, &k), -1);
    assert_int_equal(case_key_info_at(0, &k), 0);
    assert_string_equal(k.section, "domain");
    assert_string_equal(k.key, "dim");
    assert_string_equal(k.def, "required");
    assert_string_equal(k.range, "2 or 3");
    assert_int_equal(case_key_info_at(100000, &k), -1);
    int found = 0;
    for (int i = 0; case_key_info_at(i, &k) == 0; i++)
        if (strcmp(k.section, "numerics") == 0 && strcmp(k.key, "rho_min") == 0) {
            assert_string_equal(k.range, "(0, 1)");
            assert_string_equal(k.def, "0.8");
            found = 1;
        } else if (strcmp(k.section, "wall") == 0 && strcmp(k.key, "face") == 0) {
            assert_int_equal(k.named, 1);
            assert_string_equal(k.range, "3D only");
            found++;
        }
    assert_int_equal(found, 2);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_docs_state_every_key),
        cmocka_unit_test(test_key_info_bounds),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
