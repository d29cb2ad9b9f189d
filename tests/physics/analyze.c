/* analyze: measurements on spate-solve run directories for the physics tests (tests/physics/).
 *
 *   analyze still RUN_DIR --depth H --dx DX --dim D [--rho0 1000] [--g 9.81] [--floor 0]
 *                 [--x0 A --x1 B --y0 A --y1 B --z0 A --z1 B] --max-rms R --max-drift D
 *                 --max-speed S [--select-x0 A --select-x1 B]
 *                 [--max-reflections N] [--settle T]
 *       Water at rest in a tank. On every snapshot: RMS over the particles deeper than 3 dx below
 *       the initial free surface (floor + H) of (p - rho0 g (floor + H - z)) / (rho0 g H) (z: the
 *       vertical axis, y in 2D); free-surface drift = |mean height of the top layer now -
 *       initially| / dx, the top layer being the particles within 0.5 dx of the highest one in
 *       the first snapshot, followed by id; max speed / sqrt(g H). The criteria hold for the
 *       worst snapshot of the run, not the last only (a transient counts); with --settle T the
 *       pressure criterion only from t = T on (the start transient before it is printed). With
 *       --max-reflections, run/summary.txt's wall reflections (particles the frontier guard had
 *       to put back) must not exceed N. Printed, not checked (they hold by construction): the
 *       particles outside the given tank bounds, the particle count, ids and masses against the
 *       first snapshot. With --select-x0/--select-x1, only the particles whose x in the first
 *       snapshot lies in [A, B] are measured (one of two water bodies).
 *
 *   analyze front RUN_DIR --a A --ref CSV [--ref CSV ...] [--tmax 3] [--g 9.81] [--x-wall 0]
 *                 --max-err E
 *       Dam-break surge front: per snapshot the largest x of any fluid particle; Z = (x - x_wall)/a,
 *       T = t sqrt(2 g / a). For each reference CSV (# comments, header with columns T and Z) the
 *       RMS over its points with 0 < T <= tmax of (Z_sim(T) - Z_ref) / Z_ref, Z_sim interpolated
 *       linearly in T. A reference point beyond the simulated time is an error. Passes if every
 *       reference is within E.
 *
 *   analyze profile RUN_DIR --ref CSV --column NAME --time T [--axis y] [--component x] --max-l2 E
 *       Velocity profile: at the snapshot whose time is T within 1e-9 relative (an error if there
 *       is none), L2 = sqrt(sum_i (u_i - u_ref(y_i))^2 / sum_i u_ref(y_i)^2) over the fluid
 *       particles, u the velocity component --component, y the coordinate --axis, u_ref linearly
 *       interpolated from the CSV (first column: the coordinate; column NAME: the velocity).
 *
 *   analyze momentum RUN_DIR
 *       Prints "t px py pz mass" of every snapshot: the time and the fluid's total momentum
 *       sum m v (kg m/s; per unit depth in 2D) and mass, one line per snapshot.
 *
 *   analyze flow RUN_DIR --inlet NAME --outlet NAME [--from T0] [--window W] [--max-err E]
 *                [--max-balance B] [--attenuated 1]
 *       Inlets and outlets, from RUN_DIR/flow.csv: the mean discharges of the inlet (its
 *       volume in_NAME) and the outlet (out_NAME) over [T0, the last row], their relative
 *       difference (outlet - inlet) / inlet, the largest |balance| relative to the initial volume
 *       plus the volume entered, and the peaks of the inlet's prescribed q_NAME and of the
 *       outlet's discharge averaged over W rows (default 4). Passes if |difference| <= E (when
 *       given), the balance <= B (when given) and, with --attenuated 1, if the outlet's peak is
 *       lower and later than the inlet's.
 *   analyze layer RUN_DIR [--depth H --area A --x0 A --x1 B --y0 A --y1 B --max-err E
 *                 --max-mean M --max-rms R] [--max-vol V]
 *       Flood-grid depths of a layer (run/grids.h5). Over the cells whose centres lie in the map
 *       box [x0, x1] x [y0, y1]: the mean and the RMS of (depth - H) / H at the first series
 *       time (the particles as generated, H deep), and of (depth - V/A) / (V/A) at the last, V
 *       the particles' volume then and A the plan area they can spread over (the layer at rest).
 *       At every series time with a snapshot of the same time, the volume balance (sum of depth
 *       x cell area over the grid - V) / V, V = sum of m/rho. Passes if |mean| and RMS are within
 *       E at the first time, |mean| within M and RMS within R at the last, and every balance
 *       within V (default 1e-5: the series are float32). Without --depth only the balance.
 *
 *   analyze same RUN_A RUN_B
 *       The last snapshots of two runs hold bitwise identical /particles datasets (every field, in
 *       file order) and the same time and step.
 *
 * Exit status: 0 within tolerance, 1 outside it, 2 bad usage or an unreadable file. */
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grids.h"
#include "h5f.h"
#include "log.h"
#include "part.h"

#define SNAP_VERSION 1

/* ---------------------------------------------------------------- snapshots of a run dir */

typedef struct {
    int n;
    int *num;      /* snapshot numbers NNNNN, ascending */
} snap_list;

static int cmp_int(const void *a, const void *b) {
    int x = *(const int *)a, y = *(const int *)b;
    return (x > y) - (x < y);
}

static int list_snaps(const char *dir, snap_list *l) {
    memset(l, 0, sizeof *l);
    DIR *d = opendir(dir);
    if (!d) {
        fprintf(stderr, "analyze: %s: cannot open run directory: %s\n", dir, strerror(errno));
        return -1;
    }
    struct dirent *e;
    int cap = 0;
    while ((e = readdir(d))) {
        int k;
        char tail[8];
        if (strncmp(e->d_name, "snap_", 5) || strlen(e->d_name) != 13) continue;
        if (sscanf(e->d_name, "snap_%5d%7s", &k, tail) != 2 || strcmp(tail, ".h5")) continue;
        if (l->n == cap) {
            cap = cap ? 2 * cap : 64;
            int *p = realloc(l->num, cap * sizeof(int));
            if (!p) {
                closedir(d);
                return -1;
            }
            l->num = p;
        }
        l->num[l->n++] = k;
    }
    closedir(d);
    if (l->n == 0) {
        fprintf(stderr, "analyze: %s: no snapshots (snap_NNNNN.h5)\n", dir);
        free(l->num);
        return -1;
    }
    qsort(l->num, l->n, sizeof(int), cmp_int);
    return 0;
}

static void snap_path(char *buf, size_t cap, const char *dir, int num) {
    snprintf(buf, cap, "%s/snap_%05d.h5", dir, num);
}

typedef struct {
    part_set ps;
    double t;
    int64_t step;
} snap;

static int read_snap(const char *dir, int num, snap *s) {
    char path[2048];
    snap_path(path, sizeof path, dir, num);
    memset(s, 0, sizeof *s);
    hid_t f = h5f_open(path, "snapshot", SNAP_VERSION);
    if (f < 0) return -1;
    int rc = part_read_group(f, path, &s->ps);
    if (!rc)
        rc = h5f_attr_get_f64(f, ".", "time", &s->t, 1) ||
             h5f_attr_get_i64(f, ".", "step", &s->step, 1);
    h5f_close(f);
    if (rc) part_free(&s->ps);
    return rc ? -1 : 0;
}

/* ---------------------------------------------------------------- option parsing */

typedef struct {
    const char *name;
    double *val;      /* numeric option */
    const char **str; /* string option */
    int required, seen;
} opt;

/* Parses "--name value" pairs from argv[first..]; repeated --ref goes to refs. */
static int parse_opts(int argc, char **argv, int first, opt *o, int no, const char **refs,
                      int *nref, int maxref) {
    for (int i = first; i < argc; i++) {
        const char *a = argv[i];
        if (strncmp(a, "--", 2) || i + 1 >= argc) {
            fprintf(stderr, "analyze: unexpected argument '%s'\n", a);
            return -1;
        }
        const char *v = argv[++i];
        if (refs && !strcmp(a + 2, "ref")) {
            if (*nref >= maxref) {
                fprintf(stderr, "analyze: too many --ref\n");
                return -1;
            }
            refs[(*nref)++] = v;
            continue;
        }
        int k;
        for (k = 0; k < no; k++)
            if (!strcmp(a + 2, o[k].name)) break;
        if (k == no) {
            fprintf(stderr, "analyze: unknown option '%s'\n", a);
            return -1;
        }
        if (o[k].seen) {
            fprintf(stderr, "analyze: option '%s' given twice\n", a);
            return -1;
        }
        o[k].seen = 1;
        if (o[k].str) {
            *o[k].str = v;
        } else {
            char *end;
            errno = 0;
            double d = strtod(v, &end);
            if (end == v || *end || errno || !isfinite(d)) {
                fprintf(stderr, "analyze: %s: expected a number, got '%s'\n", a, v);
                return -1;
            }
            *o[k].val = d;
        }
    }
    for (int k = 0; k < no; k++)
        if (o[k].required && !o[k].seen) {
            fprintf(stderr, "analyze: missing required option --%s\n", o[k].name);
            return -1;
        }
    return 0;
}

/* ---------------------------------------------------------------- CSV tables */

typedef struct {
    int ncol, nrow;
    char **names;
    double *v; /* nrow x ncol */
} table;

static void table_free(table *t) {
    for (int c = 0; c < t->ncol; c++) free(t->names[c]);
    free(t->names);
    free(t->v);
    memset(t, 0, sizeof *t);
}

static int table_col(const table *t, const char *name) {
    for (int c = 0; c < t->ncol; c++)
        if (!strcmp(t->names[c], name)) return c;
    return -1;
}

static void strip(char *s) {
    size_t l = strlen(s);
    while (l && (s[l - 1] == '\n' || s[l - 1] == '\r' || s[l - 1] == ' ' || s[l - 1] == '\t'))
        s[--l] = 0;
}

/* Reads a CSV: lines starting with '#' and blank lines skipped, first other line the header. */
static int read_csv(const char *path, table *t) {
    memset(t, 0, sizeof *t);
    FILE *f = fopen(path, "r");
    if (!f) {
        fprintf(stderr, "analyze: %s: cannot open: %s\n", path, strerror(errno));
        return -1;
    }
    char line[8192];
    int lineno = 0, cap = 0;
    while (fgets(line, sizeof line, f)) {
        lineno++;
        strip(line);
        char *s = line;
        while (*s == ' ' || *s == '\t') s++;
        if (!*s || *s == '#') continue;
        if (!t->names) {
            for (char *tok = strtok(s, ","); tok; tok = strtok(NULL, ",")) {
                while (*tok == ' ') tok++;
                char **nn = realloc(t->names, (t->ncol + 1) * sizeof(char *));
                if (!nn) goto oom;
                t->names = nn;
                t->names[t->ncol] = strdup(tok);
                strip(t->names[t->ncol]);
                t->ncol++;
            }
            continue;
        }
        if (t->nrow == cap) {
            cap = cap ? 2 * cap : 64;
            double *nv = realloc(t->v, (size_t)cap * t->ncol * sizeof(double));
            if (!nv) goto oom;
            t->v = nv;
        }
        int c = 0;
        char *p = s;
        for (; c < t->ncol; c++) {
            char *end;
            double d = strtod(p, &end);
            if (end == p) break;
            t->v[(size_t)t->nrow * t->ncol + c] = d;
            while (*end == ' ') end++;
            if (c < t->ncol - 1) {
                if (*end != ',') break;
                p = end + 1;
            } else if (*end) {
                c = -1;
                break;
            }
        }
        if (c != t->ncol) {
            fprintf(stderr, "analyze: %s:%d: expected %d numbers separated by commas\n", path,
                    lineno, t->ncol);
            fclose(f);
            table_free(t);
            return -1;
        }
        t->nrow++;
    }
    fclose(f);
    if (!t->names || t->nrow == 0) {
        fprintf(stderr, "analyze: %s: no header or no data rows\n", path);
        table_free(t);
        return -1;
    }
    return 0;
oom:
    fclose(f);
    table_free(t);
    fprintf(stderr, "analyze: out of memory\n");
    return -1;
}

/* Linear interpolation of y(x) at xq over ascending x[0..n-1]; outside the range -> NAN. */
static double interp(const double *x, const double *y, int n, double xq) {
    if (n == 0 || xq < x[0] || xq > x[n - 1]) return NAN;
    if (n == 1) return y[0];
    int lo = 0, hi = n - 1;
    while (hi - lo > 1) {
        int m = (lo + hi) / 2;
        if (x[m] <= xq) lo = m;
        else hi = m;
    }
    double w = x[hi] > x[lo] ? (xq - x[lo]) / (x[hi] - x[lo]) : 0;
    return y[lo] + w * (y[hi] - y[lo]);
}

/* ---------------------------------------------------------------- still */

typedef struct {
    int32_t id;
    size_t i;
} id_idx;

static int cmp_id(const void *a, const void *b) {
    int32_t x = ((const id_idx *)a)->id, y = ((const id_idx *)b)->id;
    return (x > y) - (x < y);
}

/* Index of each particle sorted by id. */
static id_idx *sort_by_id(const part_set *ps) {
    id_idx *o = malloc((ps->n ? ps->n : 1) * sizeof *o);
    if (!o) return NULL;
    for (size_t i = 0; i < ps->n; i++) {
        o[i].id = ps->id[i];
        o[i].i = i;
    }
    qsort(o, ps->n, sizeof *o, cmp_id);
    return o;
}

typedef struct {
    double rms, max_abs, drift, speed;
    double at[3]; /* position of the largest |p error| */
    size_t ndeep;
} still_res;

/* Is particle i of ps among the selected ones (sel by id; NULL: all are)? */
static int still_selected(const part_set *ps, size_t i, const uint8_t *sel, int32_t nsel) {
    return !sel || (ps->id[i] >= 0 && ps->id[i] < nsel && sel[ps->id[i]]);
}

/* The pressure error, top-layer height and speed of the selected particles (sel by id, NULL:
 * all of them) into r. */
static void still_measure(const part_set *ps, int vert, double floor_z, double H, double dx,
                          double rho0, double g, const int32_t *top_ids, size_t ntop,
                          const id_idx *by_id, const uint8_t *sel, int32_t nsel, still_res *r) {
    double surf = floor_z + H, pscale = rho0 * g * H, s2 = 0, mx = 0, vmax2 = 0;
    size_t nd = 0;
    for (size_t i = 0; i < ps->n; i++) {
        if (!still_selected(ps, i, sel, nsel)) continue;
        double z = ps->x[vert][i];
        double v2 = 0;
        for (int a = 0; a < ps->dim; a++) v2 += ps->v[a][i] * ps->v[a][i];
        if (v2 > vmax2) vmax2 = v2;
        if (z >= surf - 3 * dx) continue;
        double e = (ps->p[i] - rho0 * g * (surf - z)) / pscale;
        s2 += e * e;
        if (fabs(e) > mx) {
            mx = fabs(e);
            for (int a = 0; a < 3; a++) r->at[a] = a < ps->dim ? ps->x[a][i] : 0;
        }
        nd++;
    }
    r->ndeep = nd;
    r->rms = nd ? sqrt(s2 / nd) : NAN;
    r->max_abs = mx;
    r->speed = sqrt(vmax2) / sqrt(g * H);
    /* mean height of the top layer (ids from the first snapshot), found by binary search */
    double sum = 0;
    size_t found = 0;
    for (size_t k = 0; k < ntop; k++) {
        size_t lo = 0, hi = ps->n;
        while (lo < hi) {
            size_t m = (lo + hi) / 2;
            if (by_id[m].id < top_ids[k]) lo = m + 1;
            else hi = m;
        }
        if (lo < ps->n && by_id[lo].id == top_ids[k]) {
            sum += ps->x[vert][by_id[lo].i];
            found++;
        }
    }
    r->drift = found == ntop && ntop ? sum / (double)ntop : NAN; /* mean height; drift later */
}

static int cmd_still(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "analyze still: usage: analyze still RUN_DIR --depth H --dx DX --dim D ...\n");
        return 2;
    }
    const char *dir = argv[2];
    double H = 0, dx = 0, dimd = 0, rho0 = 1000, g = 9.81, floor_z = 0, max_rms = 0, max_drift = 0,
           max_speed = 0, b[3][2] = {{0}}, sx[2] = {0, 0}, max_refl = 0, settle = 0;
    opt o[] = {{"depth", &H, NULL, 1, 0},         {"dx", &dx, NULL, 1, 0},
               {"dim", &dimd, NULL, 1, 0},        {"rho0", &rho0, NULL, 0, 0},
               {"g", &g, NULL, 0, 0},             {"floor", &floor_z, NULL, 0, 0},
               {"max-rms", &max_rms, NULL, 1, 0}, {"max-drift", &max_drift, NULL, 1, 0},
               {"max-speed", &max_speed, NULL, 1, 0},
               {"x0", &b[0][0], NULL, 0, 0},      {"x1", &b[0][1], NULL, 0, 0},
               {"y0", &b[1][0], NULL, 0, 0},      {"y1", &b[1][1], NULL, 0, 0},
               {"z0", &b[2][0], NULL, 0, 0},      {"z1", &b[2][1], NULL, 0, 0},
               {"select-x0", &sx[0], NULL, 0, 0}, {"select-x1", &sx[1], NULL, 0, 0},
               {"max-reflections", &max_refl, NULL, 0, 0}, {"settle", &settle, NULL, 0, 0}};
    int no = (int)(sizeof o / sizeof o[0]);
    if (parse_opts(argc, argv, 3, o, no, NULL, NULL, 0)) return 2;
    int dim = (int)dimd;
    if ((dim != 2 && dim != 3) || dimd != dim || H <= 0 || dx <= 0 || g <= 0 || rho0 <= 0) {
        fprintf(stderr, "analyze still: need --dim 2|3 and positive --depth, --dx, --g, --rho0\n");
        return 2;
    }
    int has[3][2];
    for (int a = 0; a < 3; a++)
        for (int s = 0; s < 2; s++) has[a][s] = o[9 + 2 * a + s].seen;
    if (dim == 2 && (has[2][0] || has[2][1])) {
        fprintf(stderr, "analyze still: --z0/--z1 in 2D\n");
        return 2;
    }
    int vert = dim - 1;
    snap_list sl;
    if (list_snaps(dir, &sl)) return 2;
    snap s0;
    if (read_snap(dir, sl.num[0], &s0)) return 2;
    if (s0.ps.dim != dim) {
        fprintf(stderr, "analyze still: snapshot has dim %d, --dim %d\n", s0.ps.dim, dim);
        return 2;
    }
    id_idx *ref = sort_by_id(&s0.ps);
    if (!ref) return 2;
    /* the selection, by id, from the first snapshot's x */
    uint8_t *sel = NULL;
    int32_t nsel = 0;
    size_t nselected = s0.ps.n;
    if (o[15].seen || o[16].seen) {
        if (!(o[15].seen && o[16].seen && sx[0] <= sx[1])) {
            fprintf(stderr, "analyze still: need both --select-x0 <= --select-x1\n");
            return 2;
        }
        for (size_t i = 0; i < s0.ps.n; i++) nsel = s0.ps.id[i] >= nsel ? s0.ps.id[i] + 1 : nsel;
        sel = calloc((size_t)nsel + 1, 1);
        if (!sel) return 2;
        nselected = 0;
        for (size_t i = 0; i < s0.ps.n; i++)
            if (s0.ps.id[i] >= 0 && s0.ps.x[0][i] >= sx[0] && s0.ps.x[0][i] <= sx[1]) {
                sel[s0.ps.id[i]] = 1;
                nselected++;
            }
    }
    /* top layer of the first snapshot */
    double ztop = -INFINITY;
    for (size_t i = 0; i < s0.ps.n; i++)
        if (still_selected(&s0.ps, i, sel, nsel)) ztop = fmax(ztop, s0.ps.x[vert][i]);
    size_t ntop = 0;
    int32_t *top = malloc((s0.ps.n ? s0.ps.n : 1) * sizeof *top);
    if (!top) return 2;
    for (size_t k = 0; k < s0.ps.n; k++)
        if (still_selected(&s0.ps, ref[k].i, sel, nsel) &&
            s0.ps.x[vert][ref[k].i] >= ztop - 0.5 * dx)
            top[ntop++] = ref[k].id; /* ascending */
    double mass0 = 0;
    for (size_t k = 0; k < s0.ps.n; k++) mass0 += s0.ps.mass[ref[k].i];

    still_res r0 = {0}, r1 = {0};
    still_measure(&s0.ps, vert, floor_z, H, dx, rho0, g, top, ntop, ref, sel, nsel, &r0);
    double ztop0 = r0.drift;
    r0.drift = 0;

    int fail = 0, outside = 0, mass_bad = 0;
    double worst_out = 0, mass_last = mass0;
    char out_msg[512] = "";
    snap last = {0};
    double speed_all = r0.speed;
    /* the criteria's worst over the run (every snapshot after the first) and when */
    double rms_all = 0, drift_all = 0, t_rms = 0, t_drift = 0, t_speed = s0.t, rms_start = 0;
    for (int k = 0; k < sl.n; k++) {
        snap s;
        if (k == 0) s = s0;
        else if (read_snap(dir, sl.num[k], &s)) return 2;
        const part_set *ps = &s.ps;
        /* bounds */
        for (size_t i = 0; i < ps->n; i++)
            for (int a = 0; a < dim && still_selected(ps, i, sel, nsel); a++) {
                double x = ps->x[a][i], d = 0;
                if (has[a][0] && x < b[a][0]) d = b[a][0] - x;
                if (has[a][1] && x > b[a][1]) d = x - b[a][1];
                if (d > 0) {
                    if (!outside)
                        snprintf(out_msg, sizeof out_msg,
                                 "first: snap_%05d t = %.6g s particle id %d axis %c at %.9g",
                                 sl.num[k], s.t, ps->id[i], "xyz"[a], x);
                    outside++;
                    worst_out = fmax(worst_out, d);
                }
            }
        if (k > 0) {
            id_idx *cur = sort_by_id(ps);
            if (!cur) return 2;
            /* count, ids and masses */
            double m = 0;
            if (ps->n != s0.ps.n) {
                if (!mass_bad)
                    printf("  mass: snap_%05d has %zu particles, first has %zu\n", sl.num[k], ps->n,
                           s0.ps.n);
                mass_bad = 1;
            } else {
                for (size_t j = 0; j < ps->n; j++) {
                    double ma = ps->mass[cur[j].i], mb = s0.ps.mass[ref[j].i];
                    if (cur[j].id != ref[j].id || memcmp(&ma, &mb, sizeof ma)) {
                        if (!mass_bad)
                            printf("  mass: snap_%05d: particle %zu (by id) has id %d mass %.17g, "
                                   "first snapshot id %d mass %.17g\n",
                                   sl.num[k], j, cur[j].id, ma, ref[j].id, mb);
                        mass_bad = 1;
                        break;
                    }
                    m += ma;
                }
                mass_last = m;
            }
            /* the criteria on this snapshot */
            still_res rk = {0};
            still_measure(ps, vert, floor_z, H, dx, rho0, g, top, ntop, cur, sel, nsel, &rk);
            rk.drift = fabs(rk.drift - ztop0) / dx;
            if (k == 1) printf("  %10s %12s %12s %12s\n", "t", "RMS p err", "drift/dx", "speed");
            printf("  %10.4g %12.5g %12.5g %12.5g\n", s.t, rk.rms, rk.drift, rk.speed);
            if (s.t < settle - 1e-9) {
                if (rk.rms > rms_start) rms_start = rk.rms;
            } else if (!(rk.rms <= rms_all)) { /* NaN (no deep particle) sticks */
                rms_all = rk.rms;
                t_rms = s.t;
            }
            if (!(rk.drift <= drift_all)) {
                drift_all = rk.drift;
                t_drift = s.t;
            }
            if (rk.speed > speed_all) {
                speed_all = rk.speed;
                t_speed = s.t;
            }
            if (k == sl.n - 1) r1 = rk;
            free(cur);
        }
        if (k == sl.n - 1) last = s;
        else if (k > 0) part_free(&s.ps);
    }
    if (sl.n == 1) {
        r1 = r0;
        rms_all = drift_all = NAN; /* nothing after the state at rest */
    }
    if (mass_last != mass0) mass_bad = 1;
    long reflections = -1;
    if (o[17].seen) {
        char sp[1100];
        snprintf(sp, sizeof sp, "%s/summary.txt", dir);
        FILE *sf = fopen(sp, "r");
        char line[256];
        while (sf && fgets(line, sizeof line, sf))
            if (sscanf(line, "reflections = %ld", &reflections) == 1) break;
        if (sf) fclose(sf);
    }

    printf("still: %s: %d snapshots, %zu particles, H = %g m, dx = %g m, dim %d\n", dir, sl.n,
           s0.ps.n, H, dx, dim);
    if (sel)
        printf("  selected: %zu particles with %g <= x <= %g initially\n", nselected, sx[0], sx[1]);
    printf("  %-32s %14s %14s %14s %10s\n", "", "first", "last", "worst (run)", "limit");
    printf("  %-32s %14.6g %14.6g\n", "t", s0.t, last.t);
    printf("  %-32s %14zu %14zu\n", "particles deeper than 3 dx", r0.ndeep, r1.ndeep);
    printf("  %-32s %14.6g %14.6g %14.6g %10g   (worst at t = %.6g s)\n",
           "RMS p error / (rho0 g H)", r0.rms, r1.rms, rms_all, max_rms, t_rms);
    if (settle > 0)
        printf("  %-32s %14s %14s %14.6g %10s   (t < %g s: the start transient, not checked)\n",
               "RMS p error, start transient", "", "", rms_start, "-", settle);
    printf("  %-32s %14.6g %14.6g\n", "max |p error| / (rho0 g H)", r0.max_abs, r1.max_abs);
    if (dim == 2) printf("  %-32s %14s (%.4g, %.4g)\n", "  at (last)", "", r1.at[0], r1.at[1]);
    else printf("  %-32s %14s (%.4g, %.4g, %.4g)\n", "  at (last)", "", r1.at[0], r1.at[1], r1.at[2]);
    printf("  %-32s %14.6g %14.6g %14.6g %10g   (worst at t = %.6g s)\n", "free-surface drift / dx",
           0.0, r1.drift, drift_all, max_drift, t_drift);
    printf("  %-32s %14.6g %14.6g %14.6g %10g   (worst at t = %.6g s)\n", "max speed / sqrt(g H)",
           r0.speed, r1.speed, speed_all, max_speed, t_speed);
    printf("  top layer: %zu particles, mean height %.9g m initially\n", ntop, ztop0);
    if (o[17].seen)
        printf("  wall reflections (summary.txt): %ld, limit %g\n", reflections, max_refl);
    /* information only: these hold by construction (the frontier guard keeps particles inside,
     * the solver never changes a mass); the reflection count is what shows the guard at work */
    printf("  particles outside the tank bounds (all snapshots): %d", outside);
    if (outside) printf(" (%s; worst by %.3g m)", out_msg, worst_out);
    printf("\n  total mass: first %.17g kg, last %.17g kg: %s\n", mass0, mass_last,
           mass_bad ? "DIFFERENT" : "identical (bitwise, per particle)");

    if (!(rms_all <= max_rms)) {
        printf("  FAIL: RMS pressure error %.4g at t = %.6g s above %.4g (checked from t = %g s)\n",
               rms_all, t_rms, max_rms, settle);
        fail = 1;
    }
    if (!(drift_all <= max_drift)) {
        printf("  FAIL: free-surface drift %.4g dx at t = %.6g s above %.4g dx\n", drift_all, t_drift,
               max_drift);
        fail = 1;
    }
    if (!(speed_all <= max_speed)) {
        printf("  FAIL: max speed %.4g sqrt(gH) at t = %.6g s above %.4g sqrt(gH)\n", speed_all,
               t_speed, max_speed);
        fail = 1;
    }
    if (o[17].seen && !(reflections >= 0 && reflections <= max_refl)) {
        printf("  FAIL: %ld wall reflections (limit %g; -1: no summary.txt)\n", reflections, max_refl);
        fail = 1;
    }
    if (!r1.ndeep) {
        printf("  FAIL: no particle deeper than 3 dx\n");
        fail = 1;
    }
    printf("still: %s\n", fail ? "FAIL" : "pass");
    free(sel);
    free(top);
    free(ref);
    part_free(&s0.ps);
    if (sl.n > 1) part_free(&last.ps);
    free(sl.num);
    return fail;
}

/* ---------------------------------------------------------------- front */

static int cmd_front(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "analyze front: usage: analyze front RUN_DIR --a A --ref CSV ... --max-err E\n");
        return 2;
    }
    const char *dir = argv[2];
    double A = 0, tmax = 3, g = 9.81, xw = 0, max_err = 0;
    const char *refs[16];
    int nref = 0;
    opt o[] = {{"a", &A, NULL, 1, 0},    {"tmax", &tmax, NULL, 0, 0},
               {"g", &g, NULL, 0, 0},    {"x-wall", &xw, NULL, 0, 0},
               {"max-err", &max_err, NULL, 1, 0}};
    if (parse_opts(argc, argv, 3, o, 5, refs, &nref, 16)) return 2;
    if (A <= 0 || g <= 0 || tmax <= 0 || nref == 0) {
        fprintf(stderr, "analyze front: need --a > 0, --g > 0, --tmax > 0 and at least one --ref\n");
        return 2;
    }
    snap_list sl;
    if (list_snaps(dir, &sl)) return 2;
    double *T = malloc(sl.n * sizeof(double)), *Z = malloc(sl.n * sizeof(double));
    if (!T || !Z) return 2;
    double tscale = sqrt(2 * g / A);
    for (int k = 0; k < sl.n; k++) {
        snap s;
        if (read_snap(dir, sl.num[k], &s)) return 2;
        double xm = -INFINITY;
        for (size_t i = 0; i < s.ps.n; i++)
            if (s.ps.kind[i] == PART_FLUID) xm = fmax(xm, s.ps.x[0][i]);
        T[k] = s.t * tscale;
        Z[k] = (xm - xw) / A;
        if (k > 0 && !(T[k] > T[k - 1])) {
            fprintf(stderr, "analyze front: %s: snapshot times not increasing at snap_%05d\n", dir,
                    sl.num[k]);
            return 2;
        }
        part_free(&s.ps);
    }
    printf("front: %s: %d snapshots, a = %g m, T = t sqrt(2g/a) up to %.4g, Z = x/a\n", dir, sl.n,
           A, T[sl.n - 1]);
    int fail = 0;
    for (int r = 0; r < nref; r++) {
        table t;
        if (read_csv(refs[r], &t)) return 2;
        int cT = table_col(&t, "T"), cZ = table_col(&t, "Z");
        if (cT < 0 || cZ < 0) {
            fprintf(stderr, "analyze front: %s: no T and Z columns in the header\n", refs[r]);
            return 2;
        }
        printf("  reference %s\n  %8s %8s %8s %9s\n", refs[r], "T", "Z_ref", "Z_sim", "rel.err");
        double s2 = 0;
        int np = 0, beyond = 0;
        for (int i = 0; i < t.nrow; i++) {
            double tt = t.v[(size_t)i * t.ncol + cT], zr = t.v[(size_t)i * t.ncol + cZ];
            if (!(tt > 0 && tt <= tmax)) continue;
            double zs = interp(T, Z, sl.n, tt);
            if (isnan(zs)) {
                printf("  %8.4g %8.4g %8s  (beyond the simulated time)\n", tt, zr, "-");
                beyond = 1;
                continue;
            }
            double e = (zs - zr) / zr;
            printf("  %8.4g %8.4g %8.4g %+9.4f\n", tt, zr, zs, e);
            s2 += e * e;
            np++;
        }
        double rms = np ? sqrt(s2 / np) : NAN;
        int bad = beyond || !(rms <= max_err);
        printf("  RMS relative error over %d points with 0 < T <= %g: %.4f (limit %g): %s\n", np,
               tmax, rms, max_err, bad ? "FAIL" : "pass");
        if (beyond) printf("  FAIL: reference points beyond the simulated time\n");
        fail |= bad;
        table_free(&t);
    }
    printf("front: %s\n", fail ? "FAIL" : "pass");
    free(T);
    free(Z);
    free(sl.num);
    return fail;
}

/* ---------------------------------------------------------------- profile */

static int axis_of(const char *s) {
    if (!strcmp(s, "x")) return 0;
    if (!strcmp(s, "y")) return 1;
    if (!strcmp(s, "z")) return 2;
    return -1;
}

static int cmd_profile(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "analyze profile: usage: analyze profile RUN_DIR --ref CSV --column NAME "
                        "--time T [--axis y] [--component x] --max-l2 E\n");
        return 2;
    }
    const char *dir = argv[2], *ref = NULL, *col = NULL, *axis_s = "y", *comp_s = "x";
    double tq = 0, max_l2 = 0;
    opt o[] = {{"ref", NULL, &ref, 1, 0},      {"column", NULL, &col, 1, 0},
               {"time", &tq, NULL, 1, 0},      {"axis", NULL, &axis_s, 0, 0},
               {"component", NULL, &comp_s, 0, 0}, {"max-l2", &max_l2, NULL, 1, 0}};
    if (parse_opts(argc, argv, 3, o, 6, NULL, NULL, 0)) return 2;
    int axis = axis_of(axis_s), comp = axis_of(comp_s);
    if (axis < 0 || comp < 0) {
        fprintf(stderr, "analyze profile: --axis and --component must be x, y or z\n");
        return 2;
    }
    table t;
    if (read_csv(ref, &t)) return 2;
    int c = table_col(&t, col);
    if (c < 0) {
        fprintf(stderr, "analyze profile: %s: no column '%s'\n", ref, col);
        return 2;
    }
    if (c == 0) {
        fprintf(stderr, "analyze profile: %s: column '%s' is the coordinate column\n", ref, col);
        return 2;
    }
    double *yr = malloc(t.nrow * sizeof(double)), *ur = malloc(t.nrow * sizeof(double));
    if (!yr || !ur) return 2;
    for (int i = 0; i < t.nrow; i++) {
        yr[i] = t.v[(size_t)i * t.ncol];
        ur[i] = t.v[(size_t)i * t.ncol + c];
        if (i > 0 && !(yr[i] > yr[i - 1])) {
            fprintf(stderr, "analyze profile: %s: coordinate column not increasing at row %d\n", ref,
                    i + 1);
            return 2;
        }
    }
    snap_list sl;
    if (list_snaps(dir, &sl)) return 2;
    snap s = {0};
    int found = -1;
    double tclose = NAN;
    for (int k = 0; k < sl.n && found < 0; k++) {
        snap tmp;
        if (read_snap(dir, sl.num[k], &tmp)) return 2;
        if (fabs(tmp.t - tq) <= 1e-9 * fabs(tq) || (tq == 0 && tmp.t == 0)) {
            found = k;
            s = tmp;
        } else {
            if (isnan(tclose) || fabs(tmp.t - tq) < fabs(tclose - tq)) tclose = tmp.t;
            part_free(&tmp.ps);
        }
    }
    if (found < 0) {
        fprintf(stderr, "analyze profile: %s: no snapshot at t = %.9g s (closest %.9g s)\n", dir, tq,
                tclose);
        return 2;
    }
    if (axis >= s.ps.dim || comp >= s.ps.dim) {
        fprintf(stderr, "analyze profile: axis or component beyond dim %d\n", s.ps.dim);
        return 2;
    }
    double se = 0, sr = 0, umax = -INFINITY, urmax = -INFINITY;
    size_t n = 0, outside = 0;
    for (size_t i = 0; i < s.ps.n; i++) {
        if (s.ps.kind[i] != PART_FLUID) continue;
        double y = s.ps.x[axis][i], u = s.ps.v[comp][i], u0 = interp(yr, ur, t.nrow, y);
        if (isnan(u0)) {
            outside++;
            continue;
        }
        se += (u - u0) * (u - u0);
        sr += u0 * u0;
        umax = fmax(umax, u);
        urmax = fmax(urmax, u0);
        n++;
    }
    double l2 = sr > 0 ? sqrt(se / sr) : NAN;
    int fail = outside > 0 || !(l2 <= max_l2);
    printf("profile: %s: snap_%05d t = %.9g s, %zu fluid particles, reference %s column %s\n", dir,
           sl.num[found], s.t, n, ref, col);
    printf("  max u_%c: simulated %.6g m/s, reference at the particles %.6g m/s (ratio %.4f)\n",
           "xyz"[comp], umax, urmax, umax / urmax);
    printf("  L2 error %.5f (limit %g)\n", l2, max_l2);
    if (outside) printf("  FAIL: %zu particles outside the reference's %c range\n", outside, "xyz"[axis]);
    printf("profile: %s\n", fail ? "FAIL" : "pass");
    part_free(&s.ps);
    table_free(&t);
    free(yr);
    free(ur);
    free(sl.num);
    return fail;
}

/* ---------------------------------------------------------------- same */

static const char *f64_fields[] = {"x", "y", "z", "vx", "vy", "vz", "rho", "p", "mass"};

static int cmd_same(int argc, char **argv) {
    if (argc != 4) {
        fprintf(stderr, "analyze same: usage: analyze same RUN_A RUN_B\n");
        return 2;
    }
    const char *dirs[2] = {argv[2], argv[3]};
    char paths[2][2048];
    hid_t f[2];
    int nsnap[2];
    for (int r = 0; r < 2; r++) {
        snap_list sl;
        if (list_snaps(dirs[r], &sl)) return 2;
        nsnap[r] = sl.n;
        snap_path(paths[r], sizeof paths[r], dirs[r], sl.num[sl.n - 1]);
        free(sl.num);
        f[r] = h5f_open(paths[r], "snapshot", SNAP_VERSION);
        if (f[r] < 0) return 2;
    }
    printf("same: %s (%d snapshots) vs %s (%d snapshots)\n", paths[0], nsnap[0], paths[1], nsnap[1]);
    int diff = 0;
    double t[2];
    int64_t st[2], cnt[2];
    for (int r = 0; r < 2; r++)
        if (h5f_attr_get_f64(f[r], ".", "time", &t[r], 1) ||
            h5f_attr_get_i64(f[r], ".", "step", &st[r], 1) ||
            h5f_attr_get_i64(f[r], "particles", "count", &cnt[r], 1))
            return 2;
    printf("  time %.17g / %.17g, step %ld / %ld, count %ld / %ld\n", t[0], t[1], (long)st[0],
           (long)st[1], (long)cnt[0], (long)cnt[1]);
    if (memcmp(&t[0], &t[1], sizeof t[0]) || st[0] != st[1] || cnt[0] != cnt[1]) diff = 1;
    for (int k = 0; k < 11; k++) {
        char path[64];
        const char *name = k < 9 ? f64_fields[k] : k == 9 ? "id" : "kind";
        snprintf(path, sizeof path, "particles/%s", name);
        void *d[2] = {NULL, NULL};
        size_t n[2] = {0, 0}, es = k < 9 ? sizeof(double) : k == 9 ? sizeof(int32_t) : 1;
        for (int r = 0; r < 2; r++) {
            int e = k < 9 ? h5f_read_f64(f[r], path, (double **)&d[r], &n[r])
                    : k == 9 ? h5f_read_i32(f[r], path, (int32_t **)&d[r], &n[r])
                             : h5f_read_u8(f[r], path, (uint8_t **)&d[r], &n[r]);
            if (e) return 2;
        }
        size_t nd = 0, first = 0;
        double maxd = 0;
        if (n[0] != n[1]) {
            printf("  %-5s lengths differ: %zu / %zu\n", name, n[0], n[1]);
            diff = 1;
        } else {
            for (size_t i = 0; i < n[0]; i++)
                if (memcmp((char *)d[0] + i * es, (char *)d[1] + i * es, es)) {
                    if (!nd) first = i;
                    nd++;
                    if (k < 9) maxd = fmax(maxd, fabs(((double *)d[0])[i] - ((double *)d[1])[i]));
                }
            if (nd) {
                printf("  %-5s %zu of %zu values differ (first at index %zu", name, nd, n[0], first);
                if (k < 9) printf(": %.17g / %.17g; max |diff| %.3g", ((double *)d[0])[first],
                                  ((double *)d[1])[first], maxd);
                printf(")\n");
                diff = 1;
            } else {
                printf("  %-5s identical (%zu values)\n", name, n[0]);
            }
        }
        free(d[0]);
        free(d[1]);
    }
    h5f_close(f[0]);
    h5f_close(f[1]);
    printf("same: %s\n", diff ? "FAIL: the last snapshots differ" : "pass: bitwise identical");
    return diff;
}

static int cmd_momentum(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: analyze momentum RUN_DIR\n");
        return 2;
    }
    snap_list l;
    if (list_snaps(argv[2], &l)) return 2;
    for (int k = 0; k < l.n; k++) {
        snap s;
        if (read_snap(argv[2], l.num[k], &s)) {
            free(l.num);
            return 2;
        }
        double p[3] = {0, 0, 0}, m = 0;
        for (size_t i = 0; i < s.ps.n; i++) {
            for (int a = 0; a < s.ps.dim; a++) p[a] += s.ps.mass[i] * s.ps.v[a][i];
            m += s.ps.mass[i];
        }
        printf("%.9g %.12g %.12g %.12g %.12g\n", s.t, p[0], p[1], p[2], m);
        part_free(&s.ps);
    }
    free(l.num);
    return 0;
}

/* the value of column c at row r of t */
static double table_at(const table *t, int r, int c) { return t->v[(size_t)r * t->ncol + c]; }

/* The peak of the outlet's discharge, (out[r + w] - out[r]) / (t[r + w] - t[r]) at the window's
 * middle time, and of the inlet's q; into *qo, *to, *qi, *ti. */
static void flow_peaks(const table *t, int ct, int cq, int co, int w, double *qo, double *to,
                       double *qi, double *ti) {
    *qo = *qi = -INFINITY;
    for (int r = 0; r < t->nrow; r++) {
        if (table_at(t, r, cq) > *qi) {
            *qi = table_at(t, r, cq);
            *ti = table_at(t, r, ct);
        }
        if (r + w >= t->nrow) continue;
        double dt = table_at(t, r + w, ct) - table_at(t, r, ct);
        double q = (table_at(t, r + w, co) - table_at(t, r, co)) / dt;
        if (q > *qo) {
            *qo = q;
            *to = 0.5 * (table_at(t, r + w, ct) + table_at(t, r, ct));
        }
    }
}

static int cmd_flow(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "analyze flow: usage: analyze flow RUN_DIR --inlet NAME --outlet NAME "
                        "[--from T0] [--window W] [--max-err E] [--max-balance B] [--attenuated 1]\n");
        return 2;
    }
    const char *inl = NULL, *outl = NULL;
    double t0 = 0, win = 4, maxerr = NAN, maxbal = NAN, att = 0;
    opt o[] = {{"inlet", NULL, &inl, 1, 0},      {"outlet", NULL, &outl, 1, 0},
               {"from", &t0, NULL, 0, 0},        {"window", &win, NULL, 0, 0},
               {"max-err", &maxerr, NULL, 0, 0}, {"max-balance", &maxbal, NULL, 0, 0},
               {"attenuated", &att, NULL, 0, 0}};
    if (parse_opts(argc, argv, 3, o, 7, NULL, NULL, 0)) return 2;
    char path[2048], cin[128], cout[128], cq[128];
    snprintf(path, sizeof path, "%s/flow.csv", argv[2]);
    snprintf(cin, sizeof cin, "in_%s", inl);
    snprintf(cq, sizeof cq, "q_%s", inl);
    snprintf(cout, sizeof cout, "out_%s", outl);
    table t;
    if (read_csv(path, &t)) return 2;
    int ct = table_col(&t, "t"), ci = table_col(&t, cin), co = table_col(&t, cout),
        cqi = table_col(&t, cq), cd = table_col(&t, "domain"), cb = table_col(&t, "balance");
    if (ct < 0 || ci < 0 || co < 0 || cqi < 0 || cd < 0 || cb < 0 || win < 1) {
        fprintf(stderr, "analyze flow: %s: no columns t, %s, %s, %s, domain, balance (or W < 1)\n",
                path, cin, cq, cout);
        table_free(&t);
        return 2;
    }
    int r0 = 0, r1 = t.nrow - 1;
    while (r0 < r1 && table_at(&t, r0, ct) < t0) r0++;
    double dt = table_at(&t, r1, ct) - table_at(&t, r0, ct);
    double qin = (table_at(&t, r1, ci) - table_at(&t, r0, ci)) / dt;
    double qout = (table_at(&t, r1, co) - table_at(&t, r0, co)) / dt, err = (qout - qin) / qin;
    double bal = 0, scale = table_at(&t, 0, cd) + table_at(&t, r1, ci);
    for (int r = 0; r < t.nrow; r++) bal = fmax(bal, fabs(table_at(&t, r, cb)) / scale);
    double po, tpo = 0, pi, tpi = 0;
    flow_peaks(&t, ct, cqi, co, (int)win, &po, &tpo, &pi, &tpi);
    printf("flow: t %.4g-%.4g s: inlet %.6g, outlet %.6g (%+.3f %%); balance at most %.3g of the "
           "volume; peaks: inlet %.6g at %.4g s, outlet %.6g at %.4g s\n",
           table_at(&t, r0, ct), table_at(&t, r1, ct), qin, qout, 100 * err, bal, pi, tpi, po, tpo);
    table_free(&t);
    int bad = 0;
    if (!isnan(maxerr) && !(fabs(err) <= maxerr)) bad = printf("flow: FAIL: discharge differs\n");
    if (!isnan(maxbal) && !(bal <= maxbal)) bad = printf("flow: FAIL: volume balance\n");
    if (att && !(po < pi && tpo > tpi)) bad = printf("flow: FAIL: not attenuated and later\n");
    return bad ? 1 : 0;
}

/* Sum of m/rho over the particles of the snapshot of run_dir at time t (1e-9 relative), or NaN
 * when there is none. */
static double layer_snap_volume(const char *run_dir, const snap_list *l, double t) {
    for (int k = 0; k < l->n; k++) {
        snap sn;
        if (read_snap(run_dir, l->num[k], &sn)) return NAN;
        double v = 0, ts = sn.t;
        for (size_t i = 0; i < sn.ps.n; i++) v += sn.ps.mass[i] / sn.ps.rho[i];
        part_free(&sn.ps);
        if (fabs(ts - t) <= 1e-9 * fmax(1, fabs(t))) return v;
    }
    return NAN;
}

/* Over the cells of series time k with centres in box (x0 x1 y0 y1): the relative error
 * (mean - H) / H of their mean depth, and the RMS of (depth - H) / H. */
static void layer_error(const grd_set *g, size_t k, double H, const double *box, double *mean,
                        double *rms) {
    double s = 0, s2 = 0;
    long n = 0;
    for (size_t r = 0; r < g->ny; r++)
        for (size_t c = 0; c < g->nx; c++) {
            double X = g->gt[0] + (c + 0.5) * g->gt[1], Y = g->gt[3] + (r + 0.5) * g->gt[5];
            if (X < box[0] || X > box[1] || Y < box[2] || Y > box[3]) continue;
            double e = (g->depth[(k * g->ny + r) * g->nx + c] - H) / H;
            s += e;
            s2 += e * e;
            n++;
        }
    *mean = n ? s / n : NAN;
    *rms = n ? sqrt(s2 / n) : NAN;
}

static int cmd_layer(int argc, char **argv) {
    double H = 0, A = 0, box[4] = {0, 0, 0, 0}, emax = 0, mmax = 0, rmax = 0, vmax = 1e-5;
    opt o[] = {{"depth", &H, NULL, 0, 0},       {"area", &A, NULL, 0, 0},
               {"x0", &box[0], NULL, 0, 0},     {"x1", &box[1], NULL, 0, 0},
               {"y0", &box[2], NULL, 0, 0},     {"y1", &box[3], NULL, 0, 0},
               {"max-err", &emax, NULL, 0, 0},  {"max-mean", &mmax, NULL, 0, 0},
               {"max-rms", &rmax, NULL, 0, 0},  {"max-vol", &vmax, NULL, 0, 0}};
    if (argc < 3 || parse_opts(argc, argv, 3, o, 10, NULL, NULL, 0) || (H > 0 && !(A > 0))) {
        fprintf(stderr, "usage: analyze layer RUN_DIR [--depth H --area A --x0 A --x1 B --y0 A "
                        "--y1 B --max-err E --max-mean M --max-rms R] [--max-vol V]\n");
        return 2;
    }
    char path[2048];
    snprintf(path, sizeof path, "%s/grids.h5", argv[2]);
    grd_set g;
    memset(&g, 0, sizeof g);
    snap_list l;
    if (grd_read_file(path, &g) || list_snaps(argv[2], &l)) return 2;
    double area = g.gt[1] * -g.gt[5], bal = 0, e0 = 0, m1 = 0, r1 = 0, m, r;
    int nbal = 0;
    for (size_t k = 0; k < g.nt; k++) {
        double vg = 0, vp = layer_snap_volume(argv[2], &l, g.time[k]);
        for (size_t c = 0; c < g.nx * g.ny; c++)
            if (!isnan(g.depth[k * g.nx * g.ny + c])) vg += g.depth[k * g.nx * g.ny + c] * area;
        double b = (vg - vp) / vp;
        printf("t %8.4f  grid volume %.6g m3  particles %.6g m3  balance %.2e", g.time[k], vg, vp, b);
        double ref = k == 0 ? H : vp / A;
        if (H > 0 && (k == 0 || (k == g.nt - 1 && !isnan(vp)))) {
            layer_error(&g, k, ref, box, &m, &r);
            printf("  against %.4f m%s: mean %+.3f %%, RMS %.3f %%", ref,
                   k == 0 ? " (as generated)" : " (V/A)", 100 * m, 100 * r);
            if (k == 0) e0 = fmax(fabs(m), r);
            else {
                m1 = fabs(m);
                r1 = r;
            }
        }
        printf("\n");
        if (!isnan(vp)) {
            bal = fmax(bal, fabs(b));
            nbal++;
        }
    }
    int ok = g.nt > 1 && nbal > 0 && e0 <= emax && m1 <= mmax && r1 <= rmax && bal <= vmax;
    printf("layer: %zu series times; depth error first (the larger of |mean| and RMS) %.3f %% "
           "(limit %g %%), last |mean| %.3f %% (limit %g %%) and RMS %.3f %% (limit %g %%); largest "
           "volume balance %.2e over %d times (limit %g): %s\n", g.nt, 100 * e0, 100 * emax,
           100 * m1, 100 * mmax, 100 * r1, 100 * rmax, bal, nbal, vmax, ok ? "pass" : "FAIL");
    grd_free(&g);
    free(l.num);
    return ok ? 0 : 1;
}

int main(int argc, char **argv) {
    log_init("analyze");
    if (argc < 2) {
        fprintf(stderr, "usage: analyze still|front|profile|same|momentum|flow|layer RUN_DIR ... "
                        "(see the source)\n");
        return 2;
    }
    if (!strcmp(argv[1], "still")) return cmd_still(argc, argv);
    if (!strcmp(argv[1], "front")) return cmd_front(argc, argv);
    if (!strcmp(argv[1], "profile")) return cmd_profile(argc, argv);
    if (!strcmp(argv[1], "same")) return cmd_same(argc, argv);
    if (!strcmp(argv[1], "momentum")) return cmd_momentum(argc, argv);
    if (!strcmp(argv[1], "flow")) return cmd_flow(argc, argv);
    if (!strcmp(argv[1], "layer")) return cmd_layer(argc, argv);
    fprintf(stderr,
            "analyze: unknown subcommand '%s' (still, front, profile, same, momentum, flow, layer)\n",
            argv[1]);
    return 2;
}
