/* case: the INI case file, parsed with libinih. See case.h and docs/case-file.md.
 *
 * How the parse works:
 * - A custom line reader feeds ini_parse_stream(), so the current line number is known in the
 *   handler (the Debian libinih is built without INI_HANDLER_LINENO), section headers are seen
 *   even for empty sections (unknown/duplicate sections are errors at their line), overlong lines
 *   are an error instead of being split silently, and indented "key = value" lines are handed to
 *   inih de-indented (inih would read them as a continuation of the previous key).
 * - Only number lists (polyline, face) may continue over indented lines.
 * - The first error stops the parse; it is kept and printed once, so the message always names the
 *   earliest bad line (a malformed line found by inih, whose line number ini_parse returns, or a
 *   key the handler rejected).
 * - Values whose valid count depends on dim (box, gravity, velocity, ...) are stored raw with
 *   their line and checked once the whole file is read. */
#include "case.h"

#include <ctype.h>
#include <stddef.h>
#include <errno.h>
#include <ini.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/types.h>

#include "log.h"

enum sec_kind {
    SEC_NONE = 0, SEC_DOMAIN, SEC_FLUID, SEC_NUMERICS, SEC_RUN, SEC_WALL, SEC_BLOCK,
    /* georeferenced sections, parsed from the tables below (GEO_*) */
    SEC_TERRAIN, SEC_PERIMETER, SEC_WATER, SEC_REGION, SEC_DAM, SEC_STRUCTURE,
    SEC_OUTPUTS, SEC_SECTION, SEC_DAMAGE
};
static const char *const sec_names[] = {"", "domain", "fluid", "numerics", "run"};

#define RAW_MAX 8
typedef struct {
    int line;            /* 0 = not given */
    int n;               /* numbers found (may exceed RAW_MAX; only the first RAW_MAX are kept) */
    double v[RAW_MAX];
} rawvec;

enum { OPEN_TOP = 64 }; /* "top" before dim is known */

enum wall_key { WK_POLYLINE, WK_BOX, WK_FACE, WK_OPEN, WK_SLIP, WK_VELOCITY, WK_N };
static const char *const wall_keys[WK_N] = {"polyline", "box", "face", "open", "slip", "velocity"};
enum block_key { BK_BOX, BK_LEVEL, BK_VELOCITY, BK_N };
static const char *const block_keys[BK_N] = {"box", "level", "velocity"};

enum gkey {
    G_DIM, G_DX, G_HOVERDX, G_PERX, G_PERY, G_PERZ, G_BOX,
    G_OUTFLOW, G_RHO0, G_NU, G_C0, G_EOS, G_GRAVITY, G_BODY,
    G_KERNEL, G_INTEGRATOR, G_CFL, G_CV, G_ALPHA, G_THETAP, G_THETAU, G_DELTA, G_RHOMIN,
    G_RHOMAX, G_DTMIN, G_BREFRESH, G_BRAYS,
    G_TEND, G_OUT, G_CKPT, G_SNAPDEFL,
    G_N
};
static const struct {
    int sec;
    const char *name;
} gkeys[G_N] = {
    [G_DIM] = {SEC_DOMAIN, "dim"},
    [G_DX] = {SEC_DOMAIN, "dx"},
    [G_HOVERDX] = {SEC_DOMAIN, "h_over_dx"},
    [G_PERX] = {SEC_DOMAIN, "periodic_x"},
    [G_PERY] = {SEC_DOMAIN, "periodic_y"},
    [G_PERZ] = {SEC_DOMAIN, "periodic_z"},
    [G_BOX] = {SEC_DOMAIN, "box"},
    [G_OUTFLOW] = {SEC_DOMAIN, "outflow"},
    [G_RHO0] = {SEC_FLUID, "rho0"},
    [G_NU] = {SEC_FLUID, "nu"},
    [G_C0] = {SEC_FLUID, "c0"},
    [G_EOS] = {SEC_FLUID, "eos"},
    [G_GRAVITY] = {SEC_FLUID, "gravity"},
    [G_BODY] = {SEC_FLUID, "body_force"},
    [G_KERNEL] = {SEC_NUMERICS, "kernel"},
    [G_INTEGRATOR] = {SEC_NUMERICS, "integrator"},
    [G_CFL] = {SEC_NUMERICS, "cfl"},
    [G_CV] = {SEC_NUMERICS, "cv"},
    [G_ALPHA] = {SEC_NUMERICS, "alpha"},
    [G_THETAP] = {SEC_NUMERICS, "theta_p"},
    [G_THETAU] = {SEC_NUMERICS, "theta_u"},
    [G_DELTA] = {SEC_NUMERICS, "delta"},
    [G_RHOMIN] = {SEC_NUMERICS, "rho_min"},
    [G_RHOMAX] = {SEC_NUMERICS, "rho_max"},
    [G_DTMIN] = {SEC_NUMERICS, "dt_min"},
    [G_BREFRESH] = {SEC_NUMERICS, "boundary_refresh"},
    [G_BRAYS] = {SEC_NUMERICS, "boundary_rays"},
    [G_TEND] = {SEC_RUN, "t_end"},
    [G_OUT] = {SEC_RUN, "output_interval"},
    [G_CKPT] = {SEC_RUN, "checkpoint_interval"},
    [G_SNAPDEFL] = {SEC_RUN, "snapshot_deflate"},
};

typedef struct {
    int keyline[WK_N];
    rawvec box, vel;
    int open_raw;
} wall_raw;

typedef struct {
    int keyline[BK_N];
    rawvec box, vel;
} block_raw;

/* ---- georeferenced sections: one key table per section kind. Each key names its type, where
 * its value goes in the section's struct (offsetof) and its checks, so one parser serves them. */
enum geo_type { GT_PATH, GT_STR, GT_NUM, GT_LIST, GT_WORD };
#define GEO_MAX_KEYS 12
#define GEO_MAX_OBJ 16
#define NOFLAG ((size_t)-1)
typedef struct {
    const char *name;
    int type;
    size_t off;                 /* value in the section struct */
    size_t has_off;             /* int flag set to 1 when given, or NOFLAG */
    int n;                      /* GT_LIST: numbers expected; GT_STR: capacity */
    double lo, hi;              /* GT_NUM range [lo, hi] (lo open when lo_open) */
    int lo_open;
    const char *words;          /* GT_WORD: '|'-separated keywords, value = index */
    int required;
} geo_key;

static const geo_key terrain_keys[] = {
    {"dem", GT_PATH, offsetof(case_terrain, dem), NOFLAG, 0, 0, 0, 0, NULL, 1},
    {"crs", GT_STR, offsetof(case_terrain, crs), NOFLAG, 256, 0, 0, 0, NULL, 0},
    {"clip", GT_LIST, offsetof(case_terrain, clip), offsetof(case_terrain, has_clip), 4, 0, 0, 0,
     NULL, 0},
    {"cell", GT_NUM, offsetof(case_terrain, cell), NOFLAG, 0, 0, INFINITY, 0, NULL, 0},
    {"resample", GT_WORD, offsetof(case_terrain, resample), NOFLAG, 0, 0, 0, 0,
     "auto|average|bilinear|cubic|nearest", 0},
    {"fill_distance", GT_NUM, offsetof(case_terrain, fill_distance), NOFLAG, 0, 0, 1000, 0, NULL,
     0},
    {"study_area", GT_PATH, offsetof(case_terrain, study_area), NOFLAG, 0, 0, 0, 0, NULL, 0},
    {"origin", GT_LIST, offsetof(case_terrain, origin), offsetof(case_terrain, has_origin), 3, 0,
     0, 0, NULL, 0},
};
static const geo_key perimeter_keys[] = {
    {"simplify", GT_NUM, offsetof(case_perimeter, simplify), NOFLAG, 0, 0, INFINITY, 0, NULL, 0},
    {"nodata", GT_WORD, offsetof(case_perimeter, nodata_walls), NOFLAG, 0, 0, 0, 0,
     "outflow|wall", 0},
    {"wall_height", GT_NUM, offsetof(case_perimeter, wall_height), NOFLAG, 0, 0, INFINITY, 1,
     NULL, 0},
    {"slip", GT_WORD, offsetof(case_perimeter, slip), NOFLAG, 0, 0, 0, 0, "free|no", 0},
};
static const geo_key water_keys[] = {
    {"polygons", GT_PATH, offsetof(case_water, polygons), NOFLAG, 0, 0, 0, 0, NULL, 1},
    {"level_attribute", GT_STR, offsetof(case_water, level_attribute), NOFLAG, 64, 0, 0, 0, NULL,
     0},
    {"level", GT_NUM, offsetof(case_water, level), offsetof(case_water, has_level), 0, -INFINITY,
     INFINITY, 0, NULL, 0},
    {"mode", GT_WORD, offsetof(case_water, mode), NOFLAG, 0, 0, 0, 0, "level|flat_lake", 0},
    {"lake_eps", GT_NUM, offsetof(case_water, lake_eps), NOFLAG, 0, 0, INFINITY, 1, NULL, 0},
    {"bathymetry", GT_WORD, offsetof(case_water, bathymetry), NOFLAG, 0, 0, 0, 0, "none|thalweg",
     0},
    {"thalweg", GT_LIST, offsetof(case_water, thalweg), offsetof(case_water, has_thalweg), 4, 0, 0,
     0, NULL, 0},
    {"volume", GT_NUM, offsetof(case_water, volume), NOFLAG, 0, 0, INFINITY, 0, NULL, 0},
};
static const geo_key region_keys[] = {
    {"polygons", GT_PATH, offsetof(case_region, polygons), NOFLAG, 0, 0, 0, 0, NULL, 1},
    {"z", GT_NUM, offsetof(case_region, z), NOFLAG, 0, -INFINITY, INFINITY, 0, NULL, 1},
};
static const geo_key dam_keys[] = {
    {"polygons", GT_PATH, offsetof(case_dam, polygons), NOFLAG, 0, 0, 0, 0, NULL, 1},
    {"width", GT_NUM, offsetof(case_dam, width), NOFLAG, 0, 0, INFINITY, 0, NULL, 0},
};
static const geo_key structure_keys[] = {
    {"mesh", GT_PATH, offsetof(case_structure, mesh), NOFLAG, 0, 0, 0, 0, NULL, 1},
    {"position", GT_LIST, offsetof(case_structure, position), NOFLAG, 3, 0, 0, 0, NULL, 0},
    {"rotation", GT_NUM, offsetof(case_structure, rotation), NOFLAG, 0, -360, 360, 0, NULL, 0},
    {"scale", GT_NUM, offsetof(case_structure, scale), NOFLAG, 0, 0, INFINITY, 1, NULL, 0},
    {"slip", GT_WORD, offsetof(case_structure, slip), NOFLAG, 0, 0, 0, 0, "free|no", 0},
};

static const geo_key outputs_keys[] = {
    {"grid_cell", GT_NUM, offsetof(case_outputs, grid_cell), NOFLAG, 0, 0, INFINITY, 0, NULL, 0},
    {"grid_interval", GT_NUM, offsetof(case_outputs, grid_interval), NOFLAG, 0, 0, INFINITY, 1,
     NULL, 0},
    {"threshold", GT_NUM, offsetof(case_outputs, threshold), NOFLAG, 0, 0, INFINITY, 1, NULL, 0},
    {"spray_filter", GT_WORD, offsetof(case_outputs, spray_filter), NOFLAG, 0, 0, 0, 0, "no|yes",
     0},
    {"min_particles", GT_NUM, offsetof(case_outputs, min_particles), NOFLAG, 0, 1, 1000, 0, NULL,
     0},
    {"monitor_interval", GT_NUM, offsetof(case_outputs, monitor_interval), NOFLAG, 0, 0, INFINITY,
     1, NULL, 0},
    {"points", GT_PATH, offsetof(case_outputs, points), NOFLAG, 0, 0, 0, 0, NULL, 0},
    {"lines", GT_PATH, offsetof(case_outputs, lines), NOFLAG, 0, 0, 0, 0, NULL, 0},
};
static const geo_key section_keys[] = {
    {"lines", GT_PATH, offsetof(case_section, lines), NOFLAG, 0, 0, 0, 0, NULL, 1},
};
static const geo_key damage_keys[] = {
    {"substations", GT_PATH, offsetof(case_damage, substations), NOFLAG, 0, 0, 0, 0, NULL, 0},
    {"type_attribute", GT_STR, offsetof(case_damage, type_attribute), NOFLAG, 64, 0, 0, 0, NULL,
     0},
    {"value_hv", GT_NUM, offsetof(case_damage, value[0]), NOFLAG, 0, 0, INFINITY, 0, NULL, 0},
    {"value_mv", GT_NUM, offsetof(case_damage, value[1]), NOFLAG, 0, 0, INFINITY, 0, NULL, 0},
    {"value_lv", GT_NUM, offsetof(case_damage, value[2]), NOFLAG, 0, 0, INFINITY, 0, NULL, 0},
    {"currency", GT_STR, offsetof(case_damage, currency), NOFLAG, 64, 0, 0, 0, NULL, 0},
    {"pos_full", GT_NUM, offsetof(case_damage, pos_full), NOFLAG, 0, 0, INFINITY, 1, NULL, 0},
    {"pos_slope", GT_NUM, offsetof(case_damage, pos_slope), NOFLAG, 0, 0, INFINITY, 1, NULL, 0},
    {"eos_threshold", GT_NUM, offsetof(case_damage, eos_threshold), NOFLAG, 0, 0, 1, 0, NULL, 0},
    {"restoration_h", GT_NUM, offsetof(case_damage, restoration_h), NOFLAG, 0, 0, INFINITY, 1,
     NULL, 0},
    {"buildings", GT_PATH, offsetof(case_damage, buildings), NOFLAG, 0, 0, 0, 0, NULL, 0},
    {"class_attribute", GT_STR, offsetof(case_damage, class_attribute), NOFLAG, 64, 0, 0, 0, NULL,
     0},
    {"curves", GT_PATH, offsetof(case_damage, curves), NOFLAG, 0, 0, 0, 0, NULL, 0},
};

/* One georeferenced section kind: its name, key table, and where its objects live in case_t. */
typedef struct {
    int sec;
    const char *name;
    const geo_key *keys;
    int nkeys;
    int named;                  /* [name:OBJ] sections, else a single [name] */
    size_t arr_off, count_off;  /* named: the array and its count in case_t; single: arr_off only */
    size_t size, name_off, line_off;
    int max;
} geo_sec;

#define GEO_N(a) ((int)(sizeof a / sizeof a[0]))
static const geo_sec geo_secs[] = {
    {SEC_TERRAIN, "terrain", terrain_keys, GEO_N(terrain_keys), 0, offsetof(case_t, terrain), 0,
     sizeof(case_terrain), NOFLAG, offsetof(case_terrain, line), 1},
    {SEC_PERIMETER, "perimeter", perimeter_keys, GEO_N(perimeter_keys), 0,
     offsetof(case_t, perimeter), 0, sizeof(case_perimeter), NOFLAG,
     offsetof(case_perimeter, line), 1},
    {SEC_WATER, "water", water_keys, GEO_N(water_keys), 1, offsetof(case_t, water),
     offsetof(case_t, nwater), sizeof(case_water), offsetof(case_water, name),
     offsetof(case_water, line), CASE_MAX_WATER},
    {SEC_REGION, "region", region_keys, GEO_N(region_keys), 1, offsetof(case_t, regions),
     offsetof(case_t, nregions), sizeof(case_region), offsetof(case_region, name),
     offsetof(case_region, line), CASE_MAX_REGIONS},
    {SEC_DAM, "dam", dam_keys, GEO_N(dam_keys), 1, offsetof(case_t, dams),
     offsetof(case_t, ndams), sizeof(case_dam), offsetof(case_dam, name),
     offsetof(case_dam, line), CASE_MAX_DAMS},
    {SEC_STRUCTURE, "structure", structure_keys, GEO_N(structure_keys), 1,
     offsetof(case_t, structures), offsetof(case_t, nstructures), sizeof(case_structure),
     offsetof(case_structure, name), offsetof(case_structure, line), CASE_MAX_STRUCTURES},
    {SEC_OUTPUTS, "outputs", outputs_keys, GEO_N(outputs_keys), 0, offsetof(case_t, outputs), 0,
     sizeof(case_outputs), NOFLAG, offsetof(case_outputs, line), 1},
    {SEC_SECTION, "section", section_keys, GEO_N(section_keys), 1, offsetof(case_t, sections),
     offsetof(case_t, nsections), sizeof(case_section), offsetof(case_section, name),
     offsetof(case_section, line), CASE_MAX_SECTIONS},
    {SEC_DAMAGE, "damage", damage_keys, GEO_N(damage_keys), 0, offsetof(case_t, damage), 0,
     sizeof(case_damage), NOFLAG, offsetof(case_damage, line), 1},
};
#define GEO_NSEC GEO_N(geo_secs)

typedef struct {
    case_t *c;
    /* reader state */
    FILE *f;
    char *buf;
    size_t bufcap;
    int lineno;
    int cont;               /* the current line continues the previous key's value */
    int keys_since_header;  /* a key was handled since the last section header (inih's prev_name) */
    int read_errno;         /* getline failed with this (0 = end of file) */
    /* current section */
    int sec, idx, secline;
    char secname[300];
    int sec_seen[5];        /* line of [domain] .. [run], 0 = not seen */
    /* key lines, raw values */
    int gline[G_N];
    rawvec dbox, gravity, body;
    wall_raw w[CASE_MAX_WALLS];
    block_raw b[CASE_MAX_BLOCKS];
    const geo_sec *geo;     /* the current georeferenced section kind, or NULL */
    int geo_line[GEO_NSEC][GEO_MAX_OBJ][GEO_MAX_KEYS]; /* line of each key given, 0 = not */
    /* first error */
    int err, err_line;
    char msg[1400];
} ctx;

static void fail(ctx *x, int line, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static void fail(ctx *x, int line, const char *fmt, ...) {
    if (x->err) return;
    x->err = 1;
    x->err_line = line;
    int k = line > 0 ? snprintf(x->msg, sizeof x->msg, "%s:%d: ", x->c->path, line)
                     : snprintf(x->msg, sizeof x->msg, "%s: ", x->c->path);
    if (k < 0) k = 0;
    if ((size_t)k >= sizeof x->msg) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(x->msg + k, sizeof x->msg - k, fmt, ap);
    va_end(ap);
}

/* ---------------------------------------------------------------- values */

static int is_sep(int ch) { return ch == ',' || isspace((unsigned char)ch); }

/* One number: the whole token, finite. */
static int num_token(const char *s, size_t len, double *v) {
    char tok[128];
    if (len == 0 || len >= sizeof tok) return -1;
    memcpy(tok, s, len);
    tok[len] = 0;
    char *end;
    errno = 0;
    double d = strtod(tok, &end);
    if (end == tok || *end != 0) return -1;
    if (!isfinite(d)) return -1;
    *v = d;
    return 0;
}

static void trim_copy(char *dst, size_t cap, const char *s) {
    while (isspace((unsigned char)*s)) s++;
    size_t n = strlen(s);
    while (n > 0 && isspace((unsigned char)s[n - 1])) n--;
    if (n >= cap) n = cap - 1;
    memcpy(dst, s, n);
    dst[n] = 0;
}

static int get_num(ctx *x, int line, const char *key, const char *value, double *v) {
    char t[256];
    trim_copy(t, sizeof t, value);
    if (num_token(t, strlen(t), v) == 0) return 0;
    if (!*t) fail(x, line, "[%s] %s: missing value (expected a number)", x->secname, key);
    else fail(x, line, "[%s] %s: expected a number, got '%s'", x->secname, key, t);
    return -1;
}

/* A list of numbers separated by blanks or commas; appends to out[*n..cap), counting every number
 * in *n even past cap. */
static int get_list(ctx *x, int line, const char *key, const char *value, double *out, int cap,
                    int *n) {
    const char *s = value;
    for (;;) {
        while (*s && is_sep(*s)) s++;
        if (!*s) break;
        const char *e = s;
        while (*e && !is_sep(*e)) e++;
        double d;
        if (num_token(s, (size_t)(e - s), &d) < 0) {
            fail(x, line, "[%s] %s: expected numbers, got '%.*s'", x->secname, key,
                 (int)(e - s) > 60 ? 60 : (int)(e - s), s);
            return -1;
        }
        if (*n < cap) out[*n] = d;
        (*n)++;
        s = e;
    }
    return 0;
}

static int get_raw(ctx *x, int line, const char *key, const char *value, rawvec *r) {
    r->line = line;
    r->n = 0;
    if (get_list(x, line, key, value, r->v, RAW_MAX, &r->n) < 0) return -1;
    if (r->n == 0) {
        fail(x, line, "[%s] %s: missing value (expected numbers)", x->secname, key);
        return -1;
    }
    return 0;
}

/* range checks: *_ok return 0 when v passes */
static int need_gt(ctx *x, int line, const char *key, double v, double lo) {
    if (v > lo) return 0;
    fail(x, line, "[%s] %s: must be > %g, got %g", x->secname, key, lo, v);
    return -1;
}
static int need_ge(ctx *x, int line, const char *key, double v, double lo) {
    if (v >= lo) return 0;
    fail(x, line, "[%s] %s: must be >= %g, got %g", x->secname, key, lo, v);
    return -1;
}
/* closed [lo, hi] unless lo_open / hi_open */
static int need_in(ctx *x, int line, const char *key, double v, double lo, int lo_open, double hi,
                   int hi_open) {
    int ok = (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
    if (ok) return 0;
    fail(x, line, "[%s] %s: must be in %c%g, %g%c, got %g", x->secname, key, lo_open ? '(' : '[',
         lo, hi, hi_open ? ')' : ']', v);
    return -1;
}

/* an integer value in [lo, hi] into *out (0), or -1 after fail() */
static int get_int_in(ctx *x, int line, const char *key, const char *value, int lo, int hi,
                      int *out) {
    double v;
    if (get_num(x, line, key, value, &v) < 0 || need_in(x, line, key, v, lo, 0, hi, 0) < 0)
        return -1;
    if (v != (int)v) {
        fail(x, line, "[%s] %s: must be an integer, got %s", x->secname, key, value);
        return -1;
    }
    *out = (int)v;
    return 0;
}

/* a keyword among `names` (case-insensitive); returns its index or -1 after fail() */
static int get_word(ctx *x, int line, const char *key, const char *value, const char *const *names,
                    int n, const char *expect) {
    char t[128];
    trim_copy(t, sizeof t, value);
    for (int i = 0; i < n; i++)
        if (strcasecmp(t, names[i]) == 0) return i;
    fail(x, line, "[%s] %s: expected %s, got '%s'", x->secname, key, expect, t);
    return -1;
}

static int get_open(ctx *x, int line, const char *key, const char *value, int *flags) {
    static const char *const names[] = {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax", "top", "none"};
    static const int bits[] = {CASE_OPEN_XMIN, CASE_OPEN_XMAX, CASE_OPEN_YMIN, CASE_OPEN_YMAX,
                               CASE_OPEN_ZMIN, CASE_OPEN_ZMAX, OPEN_TOP, 0};
    int f = 0, words = 0, none = 0;
    const char *s = value;
    for (;;) {
        while (*s && is_sep(*s)) s++;
        if (!*s) break;
        const char *e = s;
        while (*e && !is_sep(*e)) e++;
        int k = -1;
        for (int i = 0; i < 8; i++)
            if (strlen(names[i]) == (size_t)(e - s) && strncasecmp(s, names[i], e - s) == 0) k = i;
        if (k < 0) {
            fail(x, line,
                 "[%s] %s: unknown side '%.*s' (expected xmin, xmax, ymin, ymax, zmin, zmax, top or "
                 "none)",
                 x->secname, key, (int)(e - s) > 40 ? 40 : (int)(e - s), s);
            return -1;
        }
        if (k == 7) none = 1;
        f |= bits[k];
        words++;
        s = e;
    }
    if (words == 0) {
        fail(x, line, "[%s] %s: missing value (expected sides such as 'top', or 'none')",
             x->secname, key);
        return -1;
    }
    if (none && words > 1) {
        fail(x, line, "[%s] %s: 'none' cannot be combined with other sides", x->secname, key);
        return -1;
    }
    *flags = f;
    return 0;
}

/* ---------------------------------------------------------------- keys */

/* Index of `name` in the key table of a named section, or -1 after an "unknown key" error. */
static int section_key_index(ctx *x, int line, const char *name, const char *const *names, int n) {
    for (int i = 0; i < n; i++)
        if (strcmp(name, names[i]) == 0) return i;
    fail(x, line, "unknown key '%s' in [%s]", name, x->secname);
    return -1;
}

/* The error for an indented line that would continue a key other than polyline or face. */
static int fail_continuation(ctx *x, int line, const char *name) {
    fail(x, line,
         "[%s] %s: indented line continues the value of '%s', but only polyline and face "
         "lists may continue; remove the indentation",
         x->secname, name, name);
    return -1;
}

static int wall_key(ctx *x, int line, const char *name, const char *value, int cont) {
    case_wall *w = &x->c->walls[x->idx];
    wall_raw *r = &x->w[x->idx];
    int k = section_key_index(x, line, name, wall_keys, WK_N);
    if (k < 0) return -1;
    if (cont) {
        if (k != WK_POLYLINE && k != WK_FACE) {
            return fail_continuation(x, line, name);
        }
        if (get_list(x, line, name, value, w->coords, CASE_MAX_COORDS, &w->ncoords) < 0) return -1;
        goto check_coords;
    }
    if (r->keyline[k]) {
        fail(x, line, "[%s] %s: set twice (first on line %d)", x->secname, name, r->keyline[k]);
        return -1;
    }
    if (k == WK_POLYLINE || k == WK_BOX || k == WK_FACE) {
        for (int j = WK_POLYLINE; j <= WK_FACE; j++)
            if (r->keyline[j]) {
                fail(x, line, "[%s] %s: a wall has one shape, but %s is set on line %d", x->secname,
                     name, wall_keys[j], r->keyline[j]);
                return -1;
            }
    }
    r->keyline[k] = line;
    switch (k) {
    case WK_POLYLINE:
    case WK_FACE:
        w->shape = k == WK_POLYLINE ? CASE_WALL_POLYLINE : CASE_WALL_FACE;
        w->ncoords = 0;
        if (get_list(x, line, name, value, w->coords, CASE_MAX_COORDS, &w->ncoords) < 0) return -1;
        goto check_coords;
    case WK_BOX:
        w->shape = CASE_WALL_BOX;
        return get_raw(x, line, name, value, &r->box);
    case WK_OPEN:
        return get_open(x, line, name, value, &r->open_raw);
    case WK_SLIP: {
        static const char *const s[] = {"free", "no"};
        int v = get_word(x, line, name, value, s, 2, "'free' or 'no'");
        if (v < 0) return -1;
        w->slip = v == 0 ? CASE_SLIP_FREE : CASE_SLIP_NO;
        return 0;
    }
    case WK_VELOCITY:
        return get_raw(x, line, name, value, &r->vel);
    }
    return 0;
check_coords:
    if (w->ncoords > CASE_MAX_COORDS) {
        fail(x, line, "[%s] %s: too many numbers (%d, at most %d)", x->secname, name, w->ncoords,
             CASE_MAX_COORDS);
        return -1;
    }
    return 0;
}

static int block_key(ctx *x, int line, const char *name, const char *value, int cont) {
    case_block *b = &x->c->blocks[x->idx];
    block_raw *r = &x->b[x->idx];
    int k = section_key_index(x, line, name, block_keys, BK_N);
    if (k < 0) return -1;
    if (cont) {
        return fail_continuation(x, line, name);
    }
    if (r->keyline[k]) {
        fail(x, line, "[%s] %s: set twice (first on line %d)", x->secname, name, r->keyline[k]);
        return -1;
    }
    r->keyline[k] = line;
    switch (k) {
    case BK_BOX:
        return get_raw(x, line, name, value, &r->box);
    case BK_LEVEL:
        return get_num(x, line, name, value, &b->level);
    case BK_VELOCITY:
        return get_raw(x, line, name, value, &r->vel);
    }
    return 0;
}

static int get_periodic(ctx *x, int line, const char *key, const char *value, int axis) {
    case_t *c = x->c;
    double v[2];
    int n = 0;
    if (get_list(x, line, key, value, v, 2, &n) < 0) return -1;
    if (n != 2) {
        fail(x, line, "[%s] %s: expected 2 numbers (lo hi), got %d", x->secname, key, n);
        return -1;
    }
    if (!(v[1] > v[0])) {
        fail(x, line, "[%s] %s: hi must be > lo, got lo %g, hi %g", x->secname, key, v[0], v[1]);
        return -1;
    }
    c->periodic[axis] = 1;
    c->periodic_lo[axis] = v[0];
    c->periodic_hi[axis] = v[1];
    return 0;
}

static int global_key(ctx *x, int line, const char *name, const char *value, int cont) {
    case_t *c = x->c;
    int k = -1;
    for (int i = 0; i < G_N; i++)
        if (gkeys[i].sec == x->sec && strcmp(gkeys[i].name, name) == 0) k = i;
    if (k < 0) {
        fail(x, line, "unknown key '%s' in [%s]", name, x->secname);
        return -1;
    }
    if (cont) {
        return fail_continuation(x, line, name);
    }
    if (x->gline[k]) {
        fail(x, line, "[%s] %s: set twice (first on line %d)", x->secname, name, x->gline[k]);
        return -1;
    }
    x->gline[k] = line;
    double v = 0;
    switch (k) {
    case G_DIM: {
        char t[64];
        trim_copy(t, sizeof t, value);
        if (strcmp(t, "2") != 0 && strcmp(t, "3") != 0) {
            fail(x, line, "[%s] %s: must be 2 or 3, got '%s'", x->secname, name, t);
            return -1;
        }
        c->dim = t[0] - '0';
        return 0;
    }
    case G_DX:
        if (get_num(x, line, name, value, &v) < 0 || need_gt(x, line, name, v, 0) < 0) return -1;
        c->dx = v;
        return 0;
    case G_HOVERDX:
        if (get_num(x, line, name, value, &v) < 0 || need_in(x, line, name, v, 1, 0, 3, 0) < 0)
            return -1;
        c->h_over_dx = v;
        return 0;
    case G_PERX:
    case G_PERY:
    case G_PERZ:
        return get_periodic(x, line, name, value, k - G_PERX);
    case G_OUTFLOW: {
        static const char *const s[] = {"no", "yes"};
        int e = get_word(x, line, name, value, s, 2, "'yes' or 'no'");
        if (e < 0) return -1;
        c->outflow = e;
        return 0;
    }
    case G_BOX:
        c->has_box = 1;
        return get_raw(x, line, name, value, &x->dbox);
    case G_RHO0:
        if (get_num(x, line, name, value, &v) < 0 || need_gt(x, line, name, v, 0) < 0) return -1;
        c->rho0 = v;
        return 0;
    case G_NU:
        if (get_num(x, line, name, value, &v) < 0 || need_ge(x, line, name, v, 0) < 0) return -1;
        c->nu = v;
        return 0;
    case G_C0: {
        char t[64];
        trim_copy(t, sizeof t, value);
        if (strcasecmp(t, "auto") == 0) {
            c->c0 = 0;
            return 0;
        }
        if (num_token(t, strlen(t), &v) < 0) {
            fail(x, line, "[%s] %s: expected a number or 'auto', got '%s'", x->secname, name, t);
            return -1;
        }
        if (need_ge(x, line, name, v, 0) < 0) return -1;
        c->c0 = v;
        return 0;
    }
    case G_EOS: {
        static const char *const s[] = {"linear", "tait"};
        int e = get_word(x, line, name, value, s, 2, "'linear' or 'tait'");
        if (e < 0) return -1;
        c->eos = e == 0 ? CASE_EOS_LINEAR : CASE_EOS_TAIT;
        return 0;
    }
    case G_GRAVITY:
        return get_raw(x, line, name, value, &x->gravity);
    case G_BODY:
        return get_raw(x, line, name, value, &x->body);
    case G_KERNEL: {
        static const char *const s[] = {"cubic", "wendland"};
        int e = get_word(x, line, name, value, s, 2, "'cubic' or 'wendland'");
        if (e < 0) return -1;
        c->kernel = e == 0 ? CASE_KERNEL_CUBIC : CASE_KERNEL_WENDLAND;
        return 0;
    }
    case G_INTEGRATOR: {
        static const char *const s[] = {"leapfrog", "euler", "heun"};
        static const int m[] = {CASE_INT_LEAPFROG, CASE_INT_EULER, CASE_INT_HEUN};
        int e = get_word(x, line, name, value, s, 3, "'leapfrog', 'euler' or 'heun'");
        if (e < 0) return -1;
        c->integrator = m[e];
        return 0;
    }
    case G_CFL:
        if (get_num(x, line, name, value, &v) < 0 || need_in(x, line, name, v, 0, 1, 2, 0) < 0)
            return -1;
        c->cfl = v;
        return 0;
    case G_CV:
        if (get_num(x, line, name, value, &v) < 0 || need_in(x, line, name, v, 0, 1, 1, 0) < 0)
            return -1;
        c->cv = v;
        return 0;
    case G_ALPHA:
        if (get_num(x, line, name, value, &v) < 0 || need_ge(x, line, name, v, 0) < 0) return -1;
        c->alpha = v;
        return 0;
    case G_THETAP:
    case G_THETAU:
    case G_DELTA:
        if (get_num(x, line, name, value, &v) < 0 || need_in(x, line, name, v, 0, 0, 1, 0) < 0)
            return -1;
        if (k == G_THETAP) c->theta_p = v;
        else if (k == G_THETAU) c->theta_u = v;
        else c->delta = v;
        return 0;
    case G_RHOMIN:
        if (get_num(x, line, name, value, &v) < 0 || need_in(x, line, name, v, 0, 1, 1, 1) < 0)
            return -1;
        c->rho_min = v;
        return 0;
    case G_RHOMAX:
        if (get_num(x, line, name, value, &v) < 0 || need_gt(x, line, name, v, 1) < 0) return -1;
        c->rho_max = v;
        return 0;
    case G_BREFRESH:
        if (get_num(x, line, name, value, &v) < 0 || need_in(x, line, name, v, 0, 0, 1, 0) < 0)
            return -1;
        c->boundary_refresh = v;
        return 0;
    case G_BRAYS: return get_int_in(x, line, name, value, 0, 4096, &c->boundary_rays);
    case G_SNAPDEFL: return get_int_in(x, line, name, value, 0, 9, &c->snapshot_deflate);
    case G_DTMIN:
    case G_TEND:
    case G_OUT:
    case G_CKPT:
        if (get_num(x, line, name, value, &v) < 0 || need_gt(x, line, name, v, 0) < 0) return -1;
        if (k == G_DTMIN) c->dt_min = v;
        else if (k == G_TEND) c->t_end = v;
        else if (k == G_OUT) c->output_interval = v;
        else c->checkpoint_interval = v;
        return 0;
    }
    return 0;
}

/* ---------------------------------------------------------------- georeferenced sections */

/* SPHERA's substation model defaults (notes/sphera-chain.md) and the JRC curves file. */
static void case_damage_defaults(case_damage *d) {
    memset(d, 0, sizeof *d);
    snprintf(d->type_attribute, sizeof d->type_attribute, "type");
    snprintf(d->class_attribute, sizeof d->class_attribute, "class");
    d->value[0] = 41000;
    d->value[1] = 16400;
    d->value[2] = 8200;
    snprintf(d->currency, sizeof d->currency, "EUR-2018 (HAZUS-MH via SPHERA)");
    d->pos_full = 0.52;
    d->pos_slope = 1.92;
    d->eos_threshold = 0.49;
    d->restoration_h = 11;
}

static void *geo_obj(ctx *x, const geo_sec *g, int idx) {
    return (char *)x->c + g->arr_off + (size_t)idx * g->size;
}

/* Defaults of a fresh georeferenced section object (everything else is 0). */
static void geo_defaults(const geo_sec *g, void *obj) {
    memset(obj, 0, g->size);
    if (g->sec == SEC_TERRAIN) {
        case_terrain *t = obj;
        snprintf(t->crs, sizeof t->crs, "auto");
        t->fill_distance = 4;
    } else if (g->sec == SEC_PERIMETER) {
        ((case_perimeter *)obj)->nodata_walls = 1;
    } else if (g->sec == SEC_WATER) {
        case_water *w = obj;
        snprintf(w->level_attribute, sizeof w->level_attribute, "level");
        w->lake_eps = 0.05;
    } else if (g->sec == SEC_STRUCTURE) {
        ((case_structure *)obj)->scale = 1;
    } else if (g->sec == SEC_OUTPUTS) {
        ((case_outputs *)obj)->threshold = 0.05;
        ((case_outputs *)obj)->min_particles = 1;
    } else if (g->sec == SEC_DAMAGE) {
        case_damage_defaults(obj);
    }
}

/* A path from the case file, relative to the case file's folder unless absolute. */
static int resolve_path(ctx *x, int line, const char *key, const char *value, char *out) {
    char t[CASE_PATH_MAX];
    trim_copy(t, sizeof t, value);
    if (!*t) {
        fail(x, line, "[%s] %s: missing value (expected a file name)", x->secname, key);
        return -1;
    }
    const char *slash = strrchr(x->c->path, '/');
    int dirlen = t[0] == '/' || !slash ? 0 : (int)(slash - x->c->path) + 1;
    if ((size_t)dirlen + strlen(t) >= CASE_PATH_MAX) {
        fail(x, line, "[%s] %s: path too long", x->secname, key);
        return -1;
    }
    memcpy(out, x->c->path, (size_t)dirlen);
    memcpy(out + dirlen, t, strlen(t) + 1);
    return 0;
}

/* The value of a GT_WORD key: the index of the word among K->words ("a|b|c"). */
static int geo_word(ctx *x, int line, const geo_key *K, const char *value) {
    const char *names[8];
    char buf[128], expect[160];
    snprintf(buf, sizeof buf, "%s", K->words);
    int n = 0;
    for (char *p = strtok(buf, "|"); p && n < 8; p = strtok(NULL, "|")) names[n++] = p;
    expect[0] = 0;
    for (int i = 0; i < n; i++)
        snprintf(expect + strlen(expect), sizeof expect - strlen(expect), "%s'%s'",
                 i == 0 ? "" : i == n - 1 ? " or " : ", ", names[i]);
    return get_word(x, line, K->name, value, names, n, expect);
}

static int geo_key_handler(ctx *x, int line, const char *name, const char *value, int cont) {
    const geo_sec *g = x->geo;
    int k = -1;
    for (int i = 0; i < g->nkeys; i++)
        if (strcmp(name, g->keys[i].name) == 0) k = i;
    if (k < 0) {
        char known[300] = "";
        for (int i = 0; i < g->nkeys; i++)
            snprintf(known + strlen(known), sizeof known - strlen(known), "%s%s", i ? ", " : "",
                     g->keys[i].name);
        fail(x, line, "unknown key '%s' in [%s] (known: %s)", name, x->secname, known);
        return -1;
    }
    if (cont) return fail_continuation(x, line, name);
    int *kl = &x->geo_line[g - geo_secs][x->idx][k];
    if (*kl) {
        fail(x, line, "[%s] %s: set twice (first on line %d)", x->secname, name, *kl);
        return -1;
    }
    *kl = line;
    const geo_key *K = &g->keys[k];
    char *obj = geo_obj(x, g, x->idx);
    if (K->has_off != NOFLAG) *(int *)(obj + K->has_off) = 1;
    double v;
    switch (K->type) {
    case GT_PATH:
        return resolve_path(x, line, name, value, obj + K->off);
    case GT_STR: {
        char t[CASE_PATH_MAX];
        trim_copy(t, sizeof t, value);
        if (!*t || strlen(t) >= (size_t)K->n) {
            fail(x, line, "[%s] %s: %s", x->secname, name,
                 *t ? "value too long" : "missing value");
            return -1;
        }
        memcpy(obj + K->off, t, strlen(t) + 1);
        return 0;
    }
    case GT_NUM:
        if (get_num(x, line, name, value, &v) < 0) return -1;
        if (isfinite(K->hi) || isfinite(K->lo)) {
            if (!isfinite(K->hi) ? (K->lo_open ? need_gt(x, line, name, v, K->lo)
                                               : need_ge(x, line, name, v, K->lo))
                                 : need_in(x, line, name, v, K->lo, K->lo_open, K->hi, 0))
                return -1;
        }
        *(double *)(obj + K->off) = v;
        return 0;
    case GT_LIST: {
        double t[16];
        int n = 0;
        if (get_list(x, line, name, value, t, 16, &n) < 0) return -1;
        if (n != K->n) {
            fail(x, line, "[%s] %s: expected %d numbers, got %d", x->secname, name, K->n, n);
            return -1;
        }
        memcpy(obj + K->off, t, sizeof(double) * (size_t)n);
        return 0;
    }
    case GT_WORD: {
        int w = geo_word(x, line, K, value);
        if (w < 0) return -1;
        *(int *)(obj + K->off) = w;
        return 0;
    }
    }
    return 0;
}

/* The georeferenced section kind called `kind` (the part before ':'), or NULL. */
static const geo_sec *geo_find(const char *kind, size_t len) {
    for (int i = 0; i < GEO_NSEC; i++)
        if (strlen(geo_secs[i].name) == len && strncmp(kind, geo_secs[i].name, len) == 0)
            return &geo_secs[i];
    return NULL;
}

/* Enters [terrain]/[perimeter] or a named [water:OBJ] ... section (obj "" for single ones). */
static int geo_enter(ctx *x, const geo_sec *g, const char *obj, int line) {
    case_t *c = x->c;
    x->geo = g;
    x->sec = g->sec;
    x->secline = line;
    if (!g->named) {
        void *o = geo_obj(x, g, 0);
        int *ln = (int *)((char *)o + g->line_off);
        if (*ln) {
            fail(x, line, "duplicate section [%s] (first on line %d)", g->name, *ln);
            return -1;
        }
        geo_defaults(g, o);
        *(int *)((char *)o + g->line_off) = line;
        x->idx = 0;
        snprintf(x->secname, sizeof x->secname, "%s", g->name);
        return 0;
    }
    int *count = (int *)((char *)c + g->count_off);
    for (int i = 0; i < *count; i++) {
        char *o = geo_obj(x, g, i);
        if (strcmp(o + g->name_off, obj) == 0) {
            fail(x, line, "duplicate section [%s:%s] (first on line %d)", g->name, obj,
                 *(int *)(o + g->line_off));
            return -1;
        }
    }
    if (*count >= g->max || *count >= GEO_MAX_OBJ) {
        fail(x, line, "[%s:%s]: too many %s sections (at most %d)", g->name, obj, g->name, g->max);
        return -1;
    }
    x->idx = (*count)++;
    char *o = geo_obj(x, g, x->idx);
    geo_defaults(g, o);
    memcpy(o + g->name_off, obj, strlen(obj) + 1);
    *(int *)(o + g->line_off) = line;
    snprintf(x->secname, sizeof x->secname, "%s:%s", g->name, obj);
    return 0;
}

/* Checks of the georeferenced sections once the file is read: required keys, [terrain] needed by
 * the others and only in 3D, a thalweg for bathymetry = thalweg; then the defaults that depend on
 * other sections (outflow, wall_height). */
static int geo_finish(ctx *x) {
    case_t *c = x->c;
    int any = 0;
    for (int s = 0; s < GEO_NSEC; s++) {
        const geo_sec *g = &geo_secs[s];
        int n = g->named ? *(int *)((char *)c + g->count_off) : 1;
        for (int i = 0; i < n; i++) {
            char *o = geo_obj(x, g, i);
            int line = *(int *)(o + g->line_off);
            if (!line) continue;
            if (g->sec != SEC_TERRAIN) any = line;
            char sec[CASE_NAME_MAX + 16];
            if (g->named) snprintf(sec, sizeof sec, "%s:%s", g->name, o + g->name_off);
            else snprintf(sec, sizeof sec, "%s", g->name);
            for (int k = 0; k < g->nkeys; k++)
                if (g->keys[k].required && !x->geo_line[s][i][k]) {
                    fail(x, line, "[%s] needs %s = ...", sec, g->keys[k].name);
                    return -1;
                }
        }
    }
    if (any && !c->terrain.line) {
        fail(x, any, "this section needs a [terrain] section (dem = FILE)");
        return -1;
    }
    if (c->terrain.line && c->dim != 3) {
        fail(x, c->terrain.line, "[terrain]: a terrain study is 3D; set [domain] dim = 3");
        return -1;
    }
    const case_terrain *t = &c->terrain;
    if (t->has_clip && !(t->clip[2] > t->clip[0] && t->clip[3] > t->clip[1])) {
        fail(x, t->line, "[terrain] clip: expected xmin ymin xmax ymax with xmax > xmin and "
                         "ymax > ymin");
        return -1;
    }
    for (int i = 0; i < c->nwater; i++) {
        const case_water *w = &c->water[i];
        if (w->bathymetry == CASE_BATHY_THALWEG && !w->has_thalweg) {
            fail(x, w->line, "[water:%s] bathymetry = thalweg needs thalweg = x0 y0 x1 y1 (from "
                             "the dam toe to the most upstream point of the lake)", w->name);
            return -1;
        }
        if (w->volume > 0 && w->bathymetry != CASE_BATHY_THALWEG) {
            fail(x, w->line, "[water:%s] volume: only with bathymetry = thalweg", w->name);
            return -1;
        }
    }
    if (!x->gline[G_OUTFLOW]) c->outflow = c->terrain.line != 0;
    if (c->perimeter.wall_height <= 0) c->perimeter.wall_height = 10 * c->dx;
    if (!c->perimeter.line) c->perimeter.nodata_walls = 1;
    return 0;
}

static int handler(void *user, const char *section, const char *name, const char *value) {
    (void)section; /* the reader tracks sections itself (inih truncates long names) */
    ctx *x = user;
    if (x->err) return 1;
    int line = x->lineno;
    int cont = x->cont;
    x->keys_since_header = 1;
    int rc;
    if (x->sec == SEC_NONE) {
        fail(x, line, "key '%s' before any [section]", name);
        rc = -1;
    } else if (x->sec == SEC_WALL) {
        rc = wall_key(x, line, name, value, cont);
    } else if (x->sec == SEC_BLOCK) {
        rc = block_key(x, line, name, value, cont);
    } else if (x->geo) {
        rc = geo_key_handler(x, line, name, value, cont);
    } else {
        rc = global_key(x, line, name, value, cont);
    }
    return rc == 0;
}

/* ---------------------------------------------------------------- sections and lines */

static int enter_section(ctx *x, const char *name, int line) {
    case_t *c = x->c;
    x->geo = NULL;
    for (int s = SEC_DOMAIN; s <= SEC_RUN; s++) {
        if (strcmp(name, sec_names[s]) == 0) {
            if (x->sec_seen[s]) {
                fail(x, line, "duplicate section [%s] (first on line %d)", name, x->sec_seen[s]);
                return -1;
            }
            x->sec_seen[s] = line;
            x->sec = s;
            x->idx = -1;
            x->secline = line;
            memcpy(x->secname, sec_names[s], strlen(sec_names[s]) + 1);
            return 0;
        }
    }
    int kind = 0;
    const char *rest = NULL;
    const char *colon = strchr(name, ':');
    const geo_sec *g = geo_find(name, colon ? (size_t)(colon - name) : strlen(name));
    if (g && !g->named) {
        if (colon) {
            fail(x, line, "section [%s]: [%s] takes no name", name, g->name);
            return -1;
        }
        return geo_enter(x, g, "", line);
    }
    if (g) {
        kind = g->sec;
        rest = name + strlen(g->name);
    } else if (strncmp(name, "wall", 4) == 0 && (name[4] == ':' || name[4] == 0)) {
        kind = SEC_WALL;
        rest = name + 4;
    } else if (strncmp(name, "block", 5) == 0 && (name[5] == ':' || name[5] == 0)) {
        kind = SEC_BLOCK;
        rest = name + 5;
    }
    if (!kind) {
        fail(x, line,
             "unknown section [%s] (known: domain, fluid, numerics, run, wall:NAME, block:NAME, "
             "terrain, perimeter, water:NAME, region:NAME, dam:NAME, structure:NAME, outputs, "
             "section:NAME, damage)",
             name);
        return -1;
    }
    const char *what = g ? g->name : kind == SEC_WALL ? "wall" : "block";
    char obj[256];
    trim_copy(obj, sizeof obj, *rest == ':' ? rest + 1 : rest);
    if (!obj[0]) {
        fail(x, line, "section [%s] needs a name, e.g. [%s:%s]", name, what,
             kind == SEC_WALL ? "tank" : kind == SEC_BLOCK ? "water" : "main");
        return -1;
    }
    if (strlen(obj) >= CASE_NAME_MAX) {
        fail(x, line, "section [%s]: name longer than %d characters", name, CASE_NAME_MAX - 1);
        return -1;
    }
    for (const char *p = obj; *p; p++)
        if (isspace((unsigned char)*p) || *p == '[' || *p == ']') {
            fail(x, line, "section [%s]: a %s name may not contain blanks or brackets", name, what);
            return -1;
        }
    if (g) return geo_enter(x, g, obj, line);
    if (kind == SEC_WALL) {
        for (int i = 0; i < c->nwalls; i++)
            if (strcmp(c->walls[i].name, obj) == 0) {
                fail(x, line, "duplicate section [wall:%s] (first on line %d)", obj,
                     c->walls[i].line);
                return -1;
            }
        if (c->nwalls >= CASE_MAX_WALLS) {
            fail(x, line, "[wall:%s]: too many walls (at most %d)", obj, CASE_MAX_WALLS);
            return -1;
        }
        x->idx = c->nwalls++;
        case_wall *w = &c->walls[x->idx];
        memcpy(w->name, obj, strlen(obj) + 1);
        w->line = line;
        w->shape = -1;
    } else {
        for (int i = 0; i < c->nblocks; i++)
            if (strcmp(c->blocks[i].name, obj) == 0) {
                fail(x, line, "duplicate section [block:%s] (first on line %d)", obj,
                     c->blocks[i].line);
                return -1;
            }
        if (c->nblocks >= CASE_MAX_BLOCKS) {
            fail(x, line, "[block:%s]: too many blocks (at most %d)", obj, CASE_MAX_BLOCKS);
            return -1;
        }
        x->idx = c->nblocks++;
        case_block *b = &c->blocks[x->idx];
        memcpy(b->name, obj, strlen(obj) + 1);
        b->line = line;
    }
    x->sec = kind;
    x->secline = line;
    snprintf(x->secname, sizeof x->secname, "%s:%s", what, obj);
    return 0;
}

/* "name =" or "name :" at the start of s (a key line, not a continuation) */
static int looks_like_key(const char *s) {
    if (!(isalpha((unsigned char)*s) || *s == '_')) return 0;
    while (isalnum((unsigned char)*s) || *s == '_') s++;
    while (*s == ' ' || *s == '\t') s++;
    return *s == '=' || *s == ':';
}

static char *reader(char *str, int num, void *stream) {
    ctx *x = stream;
    if (x->err) return NULL;
    errno = 0;
    ssize_t len = getline(&x->buf, &x->bufcap, x->f);
    if (len < 0) {
        if (ferror(x->f)) x->read_errno = errno ? errno : EIO;
        return NULL;
    }
    x->lineno++;
    int line = x->lineno;
    char *s = x->buf;
    char *t = s;
    if (line == 1 && (unsigned char)t[0] == 0xEF && (unsigned char)t[1] == 0xBB &&
        (unsigned char)t[2] == 0xBF)
        t += 3;
    int indented = *t == ' ' || *t == '\t';
    while (*t == ' ' || *t == '\t' || *t == '\r' || *t == '\n' || *t == '\v' || *t == '\f') t++;
    char *out = s;
    x->cont = 0;
    if (*t == 0 || *t == ';' || *t == '#') {
        /* blank or comment */
    } else if (indented && x->keys_since_header && *t != '[' && !looks_like_key(t)) {
        x->cont = 1; /* inih passes it to the handler as more of the previous key's value */
        /* inih keeps inline comments on continuation lines: cut them here (';' after a blank) */
        for (char *p = t + 1; *p; p++)
            if (*p == ';' && (p[-1] == ' ' || p[-1] == '\t')) {
                p[0] = '\n';
                p[1] = 0;
                len = p + 1 - s;
                break;
            }
    } else if (*t != '[') {
        out = t; /* a key: de-indented, so that inih does not read it as a continuation */
    } else {
        out = t;
        char *q = strchr(t, ']');
        if (q) { /* without ']' inih reports the line as malformed */
            char *r = q + 1;
            while (isspace((unsigned char)*r)) r++;
            if (*r && *r != ';' && *r != '#') {
                fail(x, line, "malformed section header: text after ']'");
                return NULL;
            }
            char name[512];
            size_t n = (size_t)(q - (t + 1));
            if (n >= sizeof name) n = sizeof name - 1;
            memcpy(name, t + 1, n);
            name[n] = 0;
            char trimmed[512];
            trim_copy(trimmed, sizeof trimmed, name);
            if (enter_section(x, trimmed, line) < 0) return NULL;
            x->keys_since_header = 0;
        }
    }
    size_t outlen = (size_t)len - (size_t)(out - s);
    if (num < 3 || outlen + 1 > (size_t)num) {
        fail(x, line,
             "line too long (%zu characters, at most %d); continue long polyline/face lists on "
             "indented lines",
             outlen, num - 3);
        return NULL;
    }
    memcpy(str, out, outlen + 1);
    return str;
}

/* ---------------------------------------------------------------- checks after the parse */

static const char axis_name[3] = {'x', 'y', 'z'};

static int need_count(ctx *x, const char *sec, const char *key, const rawvec *r, int want,
                      const char *what) {
    if (r->n == want) return 0;
    fail(x, r->line, "[%s] %s: expected %d numbers (%s) in %dD, got %d", sec, key, want, what,
         x->c->dim, r->n);
    return -1;
}

static int split_box(ctx *x, const char *sec, const rawvec *r, double lo[3], double hi[3]) {
    int d = x->c->dim;
    if (need_count(x, sec, "box", r, 2 * d, d == 2 ? "x0 y0 x1 y1" : "x0 y0 z0 x1 y1 z1") < 0)
        return -1;
    for (int a = 0; a < 3; a++) {
        lo[a] = a < d ? r->v[a] : 0;
        hi[a] = a < d ? r->v[d + a] : 0;
    }
    for (int a = 0; a < d; a++)
        if (!(hi[a] > lo[a])) {
            fail(x, r->line, "[%s] box: %c1 must be > %c0, got %c0 = %g, %c1 = %g", sec,
                 axis_name[a], axis_name[a], axis_name[a], lo[a], axis_name[a], hi[a]);
            return -1;
        }
    return 0;
}

static int split_vec(ctx *x, const char *sec, const char *key, const rawvec *r, double v[3]) {
    int d = x->c->dim;
    if (need_count(x, sec, key, r, d, d == 2 ? "x y" : "x y z") < 0) return -1;
    for (int a = 0; a < 3; a++) v[a] = a < d ? r->v[a] : 0;
    return 0;
}

static int finish(ctx *x) {
    case_t *c = x->c;
    if (!x->gline[G_DIM]) fail(x, 0, "missing required key [domain] dim");
    if (!x->gline[G_DX]) fail(x, 0, "missing required key [domain] dx");
    if (!x->gline[G_TEND]) fail(x, 0, "missing required key [run] t_end");
    if (x->err) return -1;
    int d = c->dim, vert = case_vertical(c);
    double grav_default[3] = {0, 0, 0};
    grav_default[vert] = -9.81;
    if (d == 2 && x->gline[G_PERZ]) {
        fail(x, x->gline[G_PERZ], "[domain] periodic_z: only in 3D (dim = 2)");
        return -1;
    }
    if (c->has_box && split_box(x, "domain", &x->dbox, c->box_lo, c->box_hi) < 0) return -1;
    if (x->gravity.line) {
        if (split_vec(x, "fluid", "gravity", &x->gravity, c->gravity) < 0) return -1;
    } else {
        for (int a = 0; a < 3; a++) c->gravity[a] = grav_default[a];
    }
    if (x->body.line && split_vec(x, "fluid", "body_force", &x->body, c->body_force) < 0) return -1;

    for (int i = 0; i < c->nwalls; i++) {
        case_wall *w = &c->walls[i];
        wall_raw *r = &x->w[i];
        char sec[CASE_NAME_MAX + 8];
        snprintf(sec, sizeof sec, "wall:%s", w->name);
        if (w->shape < 0) {
            fail(x, w->line, "[%s] needs a shape: %s", sec,
                 d == 2 ? "polyline = x y x y ... or box = x0 y0 x1 y1"
                        : "box = x0 y0 z0 x1 y1 z1 or face = x y z  x y z  x y z [x y z]");
            return -1;
        }
        if (w->shape == CASE_WALL_POLYLINE) {
            int ln = r->keyline[WK_POLYLINE];
            if (d != 2) {
                fail(x, ln, "[%s] polyline: only in 2D (use box or face in 3D)", sec);
                return -1;
            }
            if (w->ncoords % 2) {
                fail(x, ln, "[%s] polyline: expected x y pairs, got an odd count of %d numbers", sec,
                     w->ncoords);
                return -1;
            }
            if (w->ncoords < 4) {
                fail(x, ln, "[%s] polyline: needs at least 2 points, got %d", sec, w->ncoords / 2);
                return -1;
            }
        } else if (w->shape == CASE_WALL_FACE) {
            int ln = r->keyline[WK_FACE];
            if (d != 3) {
                fail(x, ln, "[%s] face: only in 3D (use polyline or box in 2D)", sec);
                return -1;
            }
            if (w->ncoords != 9 && w->ncoords != 12) {
                fail(x, ln, "[%s] face: expected 3 or 4 vertices (9 or 12 numbers), got %d numbers",
                     sec, w->ncoords);
                return -1;
            }
        } else {
            if (split_box(x, sec, &r->box, w->box_lo, w->box_hi) < 0) return -1;
        }
        if (r->keyline[WK_OPEN]) {
            int ln = r->keyline[WK_OPEN];
            if (w->shape != CASE_WALL_BOX) {
                fail(x, ln, "[%s] open: only for box walls", sec);
                return -1;
            }
            if (d == 2 && (r->open_raw & (CASE_OPEN_ZMIN | CASE_OPEN_ZMAX))) {
                fail(x, ln, "[%s] open: zmin/zmax only in 3D", sec);
                return -1;
            }
            w->open = r->open_raw & ~OPEN_TOP;
            if (r->open_raw & OPEN_TOP) w->open |= d == 2 ? CASE_OPEN_YMAX : CASE_OPEN_ZMAX;
        } else {
            w->open = w->shape == CASE_WALL_BOX ? (d == 2 ? CASE_OPEN_YMAX : CASE_OPEN_ZMAX) : 0;
        }
        if (r->vel.line && split_vec(x, sec, "velocity", &r->vel, w->velocity) < 0) return -1;
    }

    for (int i = 0; i < c->nblocks; i++) {
        case_block *b = &c->blocks[i];
        block_raw *r = &x->b[i];
        char sec[CASE_NAME_MAX + 8];
        snprintf(sec, sizeof sec, "block:%s", b->name);
        if (!r->box.line) {
            fail(x, b->line, "[%s] needs box = %s", sec,
                 d == 2 ? "x0 y0 x1 y1" : "x0 y0 z0 x1 y1 z1");
            return -1;
        }
        if (split_box(x, sec, &r->box, b->lo, b->hi) < 0) return -1;
        if (!r->keyline[BK_LEVEL]) b->level = b->hi[vert];
        if (r->vel.line && split_vec(x, sec, "velocity", &r->vel, b->velocity) < 0) return -1;
    }

    if (geo_finish(x) < 0) return -1;
    if (!x->gline[G_OUT]) c->output_interval = c->t_end / 20;
    if (!x->gline[G_CKPT]) c->checkpoint_interval = c->output_interval;
    if (!(c->outputs.grid_interval > 0)) c->outputs.grid_interval = c->output_interval;
    if (!(c->outputs.monitor_interval > 0)) c->outputs.monitor_interval = c->output_interval / 10;
    return 0;
}

/* text of line `n` of the file, trimmed, for a malformed-line message */
static void line_text(const char *path, int n, char *out, size_t cap) {
    out[0] = 0;
    FILE *f = fopen(path, "r");
    if (!f) return;
    char *buf = NULL;
    size_t bc = 0;
    for (int i = 1; getline(&buf, &bc, f) >= 0; i++)
        if (i == n) {
            trim_copy(out, cap, buf);
            break;
        }
    free(buf);
    fclose(f);
}

/* ---------------------------------------------------------------- public */

void case_defaults(case_t *c) {
    memset(c, 0, sizeof *c);
    c->dim = 0;
    c->dx = 0;
    c->h_over_dx = 1.3;
    c->rho0 = 1000;
    c->nu = 0;
    c->c0 = 0;
    c->eos = CASE_EOS_LINEAR;
    c->kernel = CASE_KERNEL_CUBIC;
    c->integrator = CASE_INT_LEAPFROG;
    c->cfl = 0.2;
    c->cv = 0.05;
    c->alpha = 0.02;
    c->theta_p = 0.2;
    c->theta_u = 0.2;
    c->delta = 0;
    c->rho_min = 0.8;
    c->rho_max = 1.2;
    c->dt_min = 1e-9;
    c->t_end = 0;
    c->output_interval = 0;
    c->checkpoint_interval = 0;
    c->nwalls = 0;
    c->nblocks = 0;
    c->perimeter.nodata_walls = 1;
    snprintf(c->terrain.crs, sizeof c->terrain.crs, "auto");
    c->terrain.fill_distance = 4;
    c->outputs.threshold = 0.05;
    c->outputs.min_particles = 1;
    case_damage_defaults(&c->damage);
}

void case_set_dim(case_t *c, int dim) {
    c->dim = dim;
    c->gravity[0] = c->gravity[1] = c->gravity[2] = 0;
    if (dim == 2) c->gravity[1] = -9.81;
    else if (dim == 3) c->gravity[2] = -9.81;
}

int case_load(const char *path, case_t *c) {
    case_defaults(c);
    if (!path || strlen(path) >= sizeof c->path) {
        log_error("%s: case file path too long", path ? path : "(null)");
        return -1;
    }
    snprintf(c->path, sizeof c->path, "%s", path);
    ctx *x = calloc(1, sizeof *x);
    if (!x) {
        log_error("%s: out of memory", path);
        return -1;
    }
    x->c = c;
    x->f = fopen(path, "r");
    if (!x->f) {
        log_error("%s: cannot open case file: %s", path, strerror(errno));
        free(x);
        return -1;
    }
    int ret = ini_parse_stream(reader, x, handler, x);
    fclose(x->f);
    free(x->buf);
    int rc = 0;
    if (ret == -2) {
        log_error("%s: out of memory while parsing", path);
        rc = -1;
    } else if (ret > 0 && (!x->err || ret < x->err_line)) {
        char t[100];
        line_text(path, ret, t, sizeof t);
        if (t[0] == '[')
            log_error("%s:%d: malformed section header '%s' (expected '[name]')", path, ret, t);
        else
            log_error("%s:%d: malformed line '%s' (expected 'key = value', '[section]' or a "
                      "comment)",
                      path, ret, t);
        rc = -1;
    } else if (x->err) {
        log_error("%s", x->msg);
        rc = -1;
    } else if (x->read_errno) {
        log_error("%s: cannot read case file: %s", path, strerror(x->read_errno));
        rc = -1;
    } else if (ret != 0) {
        log_error("%s: cannot parse (inih returned %d)", path, ret);
        rc = -1;
    } else if (finish(x) < 0) {
        log_error("%s", x->msg);
        rc = -1;
    }
    free(x);
    return rc;
}

double case_sound_speed(const case_t *c) {
    if (c->c0 > 0) return c->c0;
    int d = c->dim, vert = case_vertical(c);
    double g = 0, hmax = 0, vmax = 0;
    for (int a = 0; a < d; a++) g += c->gravity[a] * c->gravity[a];
    g = sqrt(g);
    for (int i = 0; i < c->nblocks; i++) {
        const case_block *b = &c->blocks[i];
        double h = b->level - b->lo[vert];
        if (h > hmax) hmax = h;
        double v = 0;
        for (int a = 0; a < d; a++) v += b->velocity[a] * b->velocity[a];
        if (sqrt(v) > vmax) vmax = sqrt(v);
    }
    if (c->water_column > hmax) hmax = c->water_column;
    for (int i = 0; i < c->nwalls; i++) {
        double v = 0;
        for (int a = 0; a < d; a++) v += c->walls[i].velocity[a] * c->walls[i].velocity[a];
        if (sqrt(v) > vmax) vmax = sqrt(v);
    }
    double cg = 10 * sqrt(2 * g * hmax), cv = 10 * vmax;
    double c0 = cg > cv ? cg : cv;
    if (!(c0 > 0)) {
        log_error("%s: [fluid] c0: cannot be 'auto' without gravity or flow; set it", c->path);
        return -1;
    }
    return c0;
}
