/* maxfields: grids.h5 -> Cloud-Optimized GeoTIFFs, NetCDF-CF series and PNG quicklooks (see
 * maxfields.h). */
#include "maxfields.h"

#include <cpl_conv.h>
#include <cpl_error.h>
#include <cpl_string.h>
#include <errno.h>
#include <gdal.h>
#include <math.h>
#include <ogr_srs_api.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "../../common/grids.h"
#include "../../common/log.h"
#include "quicklook.h"

#define MXF_PATH 1100
#define MXF_DIR_MAX 900   /* longest --outdir, so every output path fits MXF_PATH */

const char *const mxf_hazard_names[MXF_HZ_N] = {
    "dry", "low (caution)", "moderate (danger for some)", "significant (danger for most)",
    "extreme (danger for all)"};

/* legend labels of the quicklook */
static const char *const mxf_hazard_legend[MXF_HZ_N] = {
    "dry", "low (HR < 0.75)", "moderate (0.75-1.25)", "significant (1.25-2)", "extreme (HR >= 2)"};

/* colours of the classes, as used on UK flood hazard maps (pale yellow to dark red) */
static const uint8_t mxf_hazard_rgb[MXF_HZ_N][3] = {
    {255, 255, 255}, {255, 237, 160}, {254, 178, 76}, {240, 59, 32}, {128, 0, 38}};

/* ---- hazard rating (FD2320/TR2) ---- */

double mxf_debris_factor(double d) { return grd_debris_factor(d); }

double mxf_hazard_rating(double d, double q) { return grd_hazard_rating(d, q); }

uint8_t mxf_hazard_class(double hr, int wet) {
    if (!wet) return MXF_HZ_NONE;
    if (hr < 0.75) return MXF_HZ_LOW;
    if (hr < 1.25) return MXF_HZ_MODERATE;
    if (hr < 2.0) return MXF_HZ_SIGNIFICANT;
    return MXF_HZ_EXTREME;
}

/* ---- options ---- */

int mxf_parse_times(const char *s, double **t, size_t *n, char *err, size_t cap) {
    *t = NULL;
    *n = 0;
    size_t k = 1;
    for (const char *p = s; *p; p++) k += *p == ',';
    double *v = malloc(k * sizeof *v);
    if (!v) {
        snprintf(err, cap, "out of memory");
        return -1;
    }
    const char *p = s;
    for (size_t i = 0; i < k; i++) {
        char *end;
        errno = 0;
        double x = strtod(p, &end);
        int bad = end == p || (*end && *end != ',') || errno == ERANGE || !isfinite(x) || x < 0;
        if (bad) {
            size_t len = strcspn(p, ",");
            snprintf(err, cap, "item %zu '%.*s': expected a time >= 0 in seconds", i + 1,
                     (int)(len > 40 ? 40 : len), p);
            free(v);
            return -1;
        }
        v[i] = x;
        p = *end ? end + 1 : end;
    }
    *t = v;
    *n = k;
    return 0;
}

double mxf_time_unit(const char *name) {
    if (!name || strcmp(name, "s") == 0) return 1;
    if (strcmp(name, "min") == 0) return 60;
    if (strcmp(name, "h") == 0) return 3600;
    return 0;
}

/* ---- rasters ---- */

/* which cells a raster's summary line counts: the wet ones, those the time reached, the classes,
 * those with terrain */
enum mxf_stat { MXF_ST_WET, MXF_ST_TIME, MXF_ST_CLASS, MXF_ST_TERRAIN };

/* which cells with terrain hold a value (the others are nodata) */
enum mxf_keep {
    MXF_KEEP_ALL,     /* every cell with a finite value */
    MXF_KEEP_WATER,   /* cells the water reached (max_depth > 0): dry is not a value */
    MXF_KEEP_REACHED  /* cells whose depth reached the solver's threshold (arrival is a time) */
};

typedef struct {
    char name[80];            /* file stem: max_depth, depth_600 */
    char title[128];          /* band description */
    const char *unit;
    float *v;                 /* Float32 values (MXF_NODATA = none); NULL for the class raster */
    uint8_t *cls;             /* hazard_class */
    uint8_t *mask;            /* cells the statistics count (owned) */
    int stat;                 /* enum mxf_stat */
    double time, asked;       /* series time and requested time of a snapshot; NaN otherwise */
    char extra[256];          /* metadata METHOD / note, "" if none */
} mxf_raster;

/* one NetCDF series file as written: its stem and size, for the summary */
typedef struct {
    const char *name;         /* series_depth, series_q */
    long long bytes;
} mxf_series_file;

typedef struct {
    const mxf_options *o;
    grd_set g;
    size_t nc;
    double thr, tunit, area;  /* wet depth, seconds per time unit, cell area */
    uint8_t *terrain, *wet;   /* per cell: has terrain; max_depth >= threshold */
    mxf_raster *r;
    size_t nr;
    char hazard_note[200];
    mxf_series_file series[2];
    size_t nseries;           /* files written (0 without a series or with --no-series) */
} mxf_ctx;

/* GDAL warnings go to log_warn; errors are kept for CPLGetLastErrorMsg(). */
static void mxf_cpl_handler(CPLErr cls, CPLErrorNum num, const char *msg) {
    (void)num;
    if (cls == CE_Warning) log_warn("GDAL: %s", msg);
}

static mxf_raster *mxf_add(mxf_ctx *x, const char *name, const char *title, const char *unit,
                           int stat) {
    mxf_raster *r = &x->r[x->nr++];
    memset(r, 0, sizeof *r);
    snprintf(r->name, sizeof r->name, "%s", name);
    snprintf(r->title, sizeof r->title, "%s", title);
    r->unit = unit;
    r->stat = stat;
    r->time = r->asked = NAN;
    r->mask = calloc(x->nc, 1);
    if (stat != MXF_ST_CLASS) r->v = malloc(x->nc * sizeof(float));
    else r->cls = malloc(x->nc);
    if (!r->mask || (!r->v && !r->cls)) return NULL;
    return r;
}

/* Whether cell i (with terrain) holds a value under rule `keep` (enum mxf_keep). */
static int mxf_kept(const mxf_ctx *x, int keep, size_t i) {
    if (keep == MXF_KEEP_WATER) return x->g.field[GRD_MAX_DEPTH][i] > 0;
    if (keep == MXF_KEEP_REACHED) return isfinite(x->g.field[GRD_ARRIVAL][i]);
    return 1;
}

/* A field as Float32 divided by `scale`; NaN, cells without terrain and the cells rule `keep`
 * leaves out (enum mxf_keep) become nodata. The statistics mask is the wet cells, for time fields
 * the cells with a value, for the terrain the cells with terrain. */
static int mxf_field(mxf_ctx *x, int f, const char *name, const char *title, const char *unit,
                     double scale, int stat, int keep) {
    mxf_raster *r = mxf_add(x, name, title, unit, stat);
    if (!r) return -1;
    const double *src = x->g.field[f];
    for (size_t i = 0; i < x->nc; i++) {
        int ok = x->terrain[i] && isfinite(src[i]) && mxf_kept(x, keep, i);
        r->v[i] = ok ? (float)(src[i] / scale) : (float)MXF_NODATA;
        r->mask[i] = stat == MXF_ST_TIME ? ok : stat == MXF_ST_TERRAIN ? x->terrain[i] : x->wet[i];
    }
    return 0;
}

double mxf_hazard_cell(const float *d, const float *qx, const float *qy, size_t nt, size_t stride,
                       double dmax, double qmax, int *raised) {
    double lb = fmax(mxf_hazard_rating(dmax, 0), isfinite(qmax) ? qmax : 0);
    if (raised) *raised = 0;
    if (nt == 0) return mxf_hazard_rating(dmax, qmax);
    double h = 0;
    for (size_t k = 0; k < nt; k++) {
        size_t j = k * stride;
        double e = mxf_hazard_rating(d[j], hypot(qx[j], qy[j]));
        if (e > h) h = e;
    }
    if (lb > h * (1 + 1e-6) + 1e-9) {
        if (raised) *raised = 1;
        return lb;
    }
    return h;
}

/* HR and its class per cell (mxf_hazard_cell), with the method in a log line. HR is nodata where
 * the water never was (like the depth); the class raster keeps those cells as class 0, dry. */
static int mxf_hazard(mxf_ctx *x) {
    mxf_raster *hr = mxf_add(x, "hazard_rating", "flood hazard rating HR = d (v + 0.5) + DF", "",
                             MXF_ST_WET);
    mxf_raster *hc = hr ? mxf_add(x, "hazard_class", "flood hazard class (FD2320)", "", MXF_ST_CLASS)
                        : NULL;
    if (!hc) return -1;
    const grd_set *g = &x->g;
    size_t raised = 0, nwet = 0, running = 0;
    for (size_t i = 0; i < x->nc; i++) {
        int up = 0;
        nwet += x->wet[i];
        double h = 0;
        if (x->terrain[i]) {
            h = g->nt ? mxf_hazard_cell(g->depth + i, g->qx + i, g->qy + i, g->nt, x->nc,
                                        g->field[GRD_MAX_DEPTH][i], g->field[GRD_MAX_Q][i], &up)
                      : mxf_hazard_cell(NULL, NULL, NULL, 0, 0, g->field[GRD_MAX_DEPTH][i],
                                        g->field[GRD_MAX_Q][i], NULL);
        }
        /* the solver's running maximum over every step is exact and bounds the rest */
        if (x->terrain[i] && g->field[GRD_MAX_HAZARD][i] > h) {
            h = g->field[GRD_MAX_HAZARD][i];
            up = 0;
            running++;
        }
        raised += up && x->wet[i];
        hr->v[i] = x->terrain[i] && mxf_kept(x, MXF_KEEP_WATER, i) ? (float)h : (float)MXF_NODATA;
        hr->mask[i] = hc->mask[i] = x->wet[i];
        hc->cls[i] = x->terrain[i] ? mxf_hazard_class(h, x->wet[i]) : MXF_CLASS_NODATA;
    }
    if (running)
        snprintf(x->hazard_note, sizeof x->hazard_note,
                 "the solver's running maximum over every step (max_hazard of the grids file) "
                 "in %zu cells; elsewhere the series", running);
    else if (g->nt > 0)
        snprintf(x->hazard_note, sizeof x->hazard_note,
                 "max over the %zu series times of |q| + 0.5 d + DF(d), at least max(max_q, "
                 "0.5 max_depth + DF(max_depth)) (raised so in %zu wet cells)", g->nt, raised);
    else
        snprintf(x->hazard_note, sizeof x->hazard_note,
                 "no time series: max_q + 0.5 max_depth + DF(max_depth), an upper bound");
    if (raised)
        log_warn("%s: hazard_rating: the series (%zu times) misses the peak of %zu of %zu wet "
                 "cells; a shorter [outputs] grid_interval samples it better", x->o->grids, g->nt,
                 raised, nwet);
    snprintf(hr->extra, sizeof hr->extra, "%s; DF = 0 (d <= 0.25 m), 0.5 (<= 0.75 m), 1",
             x->hazard_note);
    snprintf(hc->extra, sizeof hc->extra,
             "low HR < 0.75, moderate < 1.25, significant < 2.0, extreme >= 2.0; 0 = not wet "
             "(max depth < %g m)", x->thr);
    return 0;
}

/* Index of the series time nearest to t. */
static size_t mxf_nearest(const grd_set *g, double t) {
    size_t best = 0;
    for (size_t k = 1; k < g->nt; k++)
        if (fabs(g->time[k] - t) < fabs(g->time[best] - t)) best = k;
    return best;
}

static void mxf_time_name(char *buf, size_t cap, double t) {
    if (t == floor(t) && t < 1e12) snprintf(buf, cap, "%.0f", t);
    else snprintf(buf, cap, "%g", t);
}

/* A time must lie within the series, give or take half a sampling interval. */
static int mxf_check_times(const mxf_ctx *x) {
    const grd_set *g = &x->g;
    if (x->o->ntimes == 0) return 0;
    if (g->nt == 0) {
        log_error("%s: --times: the file has no time series of depth and q (nothing to take "
                  "depth_<t> from; see [outputs] grid_interval)", x->o->grids);
        return -1;
    }
    double t0 = g->time[0], t1 = g->time[g->nt - 1];
    double tol = g->nt > 1 ? 0.5 * (t1 - t0) / (double)(g->nt - 1) : 0.5 * fmax(fabs(t0), 1.0);
    for (size_t k = 0; k < x->o->ntimes; k++) {
        double t = x->o->times[k];
        if (t < t0 - tol || t > t1 + tol) {
            log_error("%s: --times: %g s is outside the series (%zu times from %g to %g s)",
                      x->o->grids, t, g->nt, t0, t1);
            return -1;
        }
    }
    return 0;
}

/* Series time k of the depth (q = 0) or of |q| (q = 1) into v (one value per cell): nodata where
 * the cell has no terrain or no water (depth 0) at that time. */
static void mxf_series_slice(const mxf_ctx *x, int q, size_t k, float *v) {
    const float *d = x->g.depth + k * x->nc, *qx = x->g.qx + k * x->nc, *qy = x->g.qy + k * x->nc;
    for (size_t i = 0; i < x->nc; i++) {
        double s = q ? hypot(qx[i], qy[i]) : d[i];
        v[i] = x->terrain[i] && d[i] > 0 && isfinite(s) ? (float)s : (float)MXF_NODATA;
    }
}

/* depth_<t> and q_<t> (|q|) at the series time nearest each requested time; nodata where the
 * depth is 0 at that time (no water there). */
static int mxf_snapshots(mxf_ctx *x) {
    const grd_set *g = &x->g;
    for (size_t k = 0; k < x->o->ntimes; k++) {
        double asked = x->o->times[k];
        size_t it = mxf_nearest(g, asked);
        char tn[40], name[80];
        mxf_time_name(tn, sizeof tn, asked);
        snprintf(name, sizeof name, "depth_%s", tn);
        int dup = 0;
        for (size_t j = 0; j < x->nr; j++) dup |= strcmp(x->r[j].name, name) == 0;
        if (dup) continue;
        for (int q = 0; q < 2; q++) {
            snprintf(name, sizeof name, "%s_%s", q ? "q" : "depth", tn);
            char title[128];
            snprintf(title, sizeof title, "%s at t = %g s", q ? "unit discharge |q|" : "water depth",
                     g->time[it]);
            mxf_raster *r = mxf_add(x, name, title, q ? "m2/s" : "m", MXF_ST_WET);
            if (!r) return -1;
            r->time = g->time[it];
            r->asked = asked;
            const float *d = g->depth + it * x->nc;
            mxf_series_slice(x, q, it, r->v);
            for (size_t i = 0; i < x->nc; i++) r->mask[i] = x->terrain[i] && d[i] >= x->thr;
        }
    }
    return 0;
}

static int mxf_build(mxf_ctx *x) {
    const char *tu = x->o->time_unit ? x->o->time_unit : "s";
    size_t cap = 10 + 2 * x->o->ntimes;
    x->r = calloc(cap, sizeof *x->r);
    x->terrain = malloc(x->nc);
    x->wet = malloc(x->nc);
    if (!x->r || !x->terrain || !x->wet) goto oom;
    for (size_t i = 0; i < x->nc; i++) {
        x->terrain[i] = isfinite(x->g.field[GRD_TERRAIN_Z][i]);
        x->wet[i] = x->terrain[i] && x->g.field[GRD_MAX_DEPTH][i] >= x->thr;
    }
    if (mxf_field(x, GRD_MAX_DEPTH, "max_depth", "maximum water depth", "m", 1, MXF_ST_WET,
                  MXF_KEEP_WATER) ||
        mxf_field(x, GRD_MAX_Q, "max_q", "maximum unit discharge |q|", "m2/s", 1, MXF_ST_WET,
                  MXF_KEEP_WATER) ||
        mxf_field(x, GRD_MAX_SPEED, "max_speed", "maximum depth-averaged speed", "m/s", 1,
                  MXF_ST_WET, MXF_KEEP_WATER) ||
        mxf_field(x, GRD_MAX_LEVEL, "max_level", "maximum water-surface elevation", "m", 1,
                  MXF_ST_WET, MXF_KEEP_WATER) ||
        mxf_field(x, GRD_ARRIVAL, "arrival_time", "flood arrival time", tu, x->tunit, MXF_ST_TIME,
                  MXF_KEEP_ALL) ||
        mxf_field(x, GRD_T_MAX_DEPTH, "time_of_max_depth", "time of maximum depth", tu, x->tunit,
                  MXF_ST_TIME, MXF_KEEP_ALL) ||
        mxf_field(x, GRD_WET_DURATION, "wet_duration", "time wet", tu, x->tunit, MXF_ST_WET,
                  MXF_KEEP_REACHED) ||
        mxf_hazard(x) ||
        mxf_field(x, GRD_TERRAIN_Z, "terrain", "ground elevation", "m", 1, MXF_ST_TERRAIN,
                  MXF_KEEP_ALL) ||
        mxf_snapshots(x))
        goto oom;
    for (size_t i = 0; i < x->nr; i++)
        if (strcmp(x->r[i].name, "arrival_time") == 0 || strcmp(x->r[i].name, "wet_duration") == 0)
            snprintf(x->r[i].extra, sizeof x->r[i].extra, "%s depth >= %g m (the solver's threshold)",
                     x->r[i].name[0] == 'a' ? "first time with" : "time with", x->g.threshold);
    return 0;
oom:
    log_error("%s: out of memory for %zu x %zu rasters", x->o->grids, x->g.nx, x->g.ny);
    return -1;
}

static void mxf_free(mxf_ctx *x) {
    for (size_t i = 0; i < x->nr; i++) {
        free(x->r[i].v);
        free(x->r[i].cls);
        free(x->r[i].mask);
    }
    free(x->r);
    free(x->terrain);
    free(x->wet);
    grd_free(&x->g);
}

/* ---- summary ---- */

static void mxf_summary(const mxf_ctx *x, const mxf_raster *r) {
    char when[160] = "";
    if (isfinite(r->time))
        snprintf(when, sizeof when, " (series time %g s, nearest to %g s)", r->time, r->asked);
    if (r->stat == MXF_ST_CLASS) {
        char line[512];
        size_t len = 0;
        line[0] = '\0';
        for (int k = 1; k < MXF_HZ_N; k++) {
            size_t n = 0;
            for (size_t i = 0; i < x->nc; i++) n += r->cls[i] == k;
            len += (size_t)snprintf(line + len, sizeof line - len, "%s%.*s %zu cell%s (%.6g m2)",
                                    k > 1 ? ", " : "", (int)strcspn(mxf_hazard_names[k], " "),
                                    mxf_hazard_names[k], n, n == 1 ? "" : "s",
                                    (double)n * x->area);
            if (len >= sizeof line) break;
        }
        log_info("%s.tif: %s", r->name, line);
        return;
    }
    size_t n = 0;
    double lo = INFINITY, hi = -INFINITY, sum = 0;
    for (size_t i = 0; i < x->nc; i++) {
        if (!r->mask[i] || r->v[i] == (float)MXF_NODATA) continue;
        double v = r->v[i];
        n++;
        sum += v;
        if (v < lo) lo = v;
        if (v > hi) hi = v;
    }
    const char *what = r->stat == MXF_ST_TIME      ? "reached"
                       : r->stat == MXF_ST_TERRAIN ? "terrain"
                                                   : "wet";
    if (n == 0) {
        log_info("%s.tif%s: no %s cells", r->name, when, what);
        return;
    }
    log_info("%s.tif%s: min %.4g max %.4g mean %.4g%s%s over %zu %s cell%s, area %.6g m2 "
             "(%.4g ha)", r->name, when, lo, hi, sum / (double)n, r->unit[0] ? " " : "", r->unit,
             n, what, n == 1 ? "" : "s", (double)n * x->area, (double)n * x->area / 1e4);
}

/* One line per NetCDF series written, or why none was. */
static void mxf_series_summary(const mxf_ctx *x) {
    const grd_set *g = &x->g;
    if (!x->o->series) log_info("--no-series: no series_depth.nc, series_q.nc");
    else if (g->nt == 0)
        log_info("%s: no time series of depth and q: no series_depth.nc, series_q.nc", x->o->grids);
    for (size_t k = 0; k < x->nseries; k++)
        log_info("%s.nc: %zu times from %g to %g s, %zu x %zu cells, %lld bytes", x->series[k].name,
                 g->nt, g->time[0], g->time[g->nt - 1], g->nx, g->ny, x->series[k].bytes);
}

/* Minimum and maximum of r over its mask (for the quicklook scale); 0 when the mask is empty. */
static void mxf_range(const mxf_ctx *x, const mxf_raster *r, double *lo, double *hi) {
    *lo = INFINITY;
    *hi = -INFINITY;
    for (size_t i = 0; i < x->nc; i++)
        if (r->mask[i] && r->v[i] != (float)MXF_NODATA) {
            if (r->v[i] < *lo) *lo = r->v[i];
            if (r->v[i] > *hi) *hi = r->v[i];
        }
    if (*lo > *hi) *lo = *hi = 0;
}

/* ---- writing ---- */

/* One output, written at tmp and renamed to final by mxf_commit; an entry with an empty tmp
 * removes an older final instead (a series this run does not write). */
typedef struct {
    char final[MXF_PATH], tmp[MXF_PATH + 8];
    int gdal;                 /* a raster GDAL opens: a stale <final>.aux.xml goes with it */
} mxf_out;

static void mxf_aux(char *buf, size_t cap, const char *path) {
    snprintf(buf, cap, "%s.aux.xml", path);
}

/* Removes every tmp file written so far. */
static void mxf_discard(mxf_out *out, size_t n) {
    for (size_t i = 0; i < n; i++)
        if (out[i].tmp[0]) unlink(out[i].tmp);
}

/* Renames every tmp file into place and removes the finals of the entries without one. A stale
 * <final>.aux.xml beside a raster is removed too: spate writes none (everything is in the files),
 * and an older one (of an earlier spate, or of `gdalinfo -stats`) would override the statistics
 * and names in the new file. A name taken by something other than a plain file is refused before
 * anything is renamed, so the outputs change all together or not at all. */
static int mxf_commit(mxf_out *out, size_t n) {
    char faux[MXF_PATH + 24];
    for (size_t i = 0; i < n; i++) {
        struct stat st;
        mxf_aux(faux, sizeof faux, out[i].final);
        const char *p = lstat(out[i].final, &st) == 0 && !S_ISREG(st.st_mode) ? out[i].final
                        : out[i].gdal && lstat(faux, &st) == 0 && !S_ISREG(st.st_mode) ? faux
                                                                                      : NULL;
        if (p) {
            log_error("%s: exists and is not a plain file; no output written", p);
            mxf_discard(out, n);
            return -1;
        }
    }
    for (size_t i = 0; i < n; i++) {
        mxf_aux(faux, sizeof faux, out[i].final);
        if (out[i].gdal) unlink(faux);
        if (!out[i].tmp[0]) {
            if (unlink(out[i].final) == 0)
                log_info("%s: removed (an earlier run's; this run writes none)", out[i].final);
            continue;
        }
        if (rename(out[i].tmp, out[i].final) < 0) {
            log_error("%s: cannot rename %s over it: %s", out[i].final, out[i].tmp, strerror(errno));
            mxf_discard(out + i, n - i);
            return -1;
        }
    }
    return 0;
}

/* Colour table and class names of hazard_class. The names are band metadata CLASS_<k>, which
 * GeoTIFF keeps in the file (GDAL_METADATA tag); GDAL's category names and raster attribute
 * tables would go to a .aux.xml side-car only, so they are not set. */
static void mxf_class_style(GDALRasterBandH b) {
    GDALColorTableH ct = GDALCreateColorTable(GPI_RGB);
    for (int k = 0; k < 256; k++) {
        GDALColorEntry e = {0, 0, 0, 0};
        if (k > 0 && k < MXF_HZ_N) {
            e.c1 = mxf_hazard_rgb[k][0];
            e.c2 = mxf_hazard_rgb[k][1];
            e.c3 = mxf_hazard_rgb[k][2];
            e.c4 = 255;
        } else if (k == 0) {
            e.c1 = e.c2 = e.c3 = 255;
        }
        GDALSetColorEntry(ct, k, &e);
    }
    GDALSetRasterColorTable(b, ct);
    GDALDestroyColorTable(ct);
    for (int k = 0; k < MXF_HZ_N; k++) {
        char key[32];
        snprintf(key, sizeof key, "CLASS_%d", k);
        GDALSetMetadataItem(b, key, mxf_hazard_names[k], NULL);
    }
}

static void mxf_metadata(const mxf_ctx *x, GDALDatasetH m, GDALRasterBandH b, const mxf_raster *r) {
    char v[64];
    GDALSetDescription(b, r->title);
    GDALSetRasterUnitType(b, r->unit);
    GDALSetMetadataItem(b, "SPATE_FIELD", r->name, NULL);
    GDALSetMetadataItem(b, "UNITS", r->unit[0] ? r->unit : r->cls ? "class" : "dimensionless", NULL);
    if (isfinite(r->time)) {
        snprintf(v, sizeof v, "%.17g", r->time);
        GDALSetMetadataItem(b, "TIME_S", v, NULL);
        snprintf(v, sizeof v, "%.17g", r->asked);
        GDALSetMetadataItem(b, "TIME_REQUESTED_S", v, NULL);
    }
    if (r->extra[0]) GDALSetMetadataItem(b, "METHOD", r->extra, NULL);
    snprintf(v, sizeof v, "%.17g", x->thr);
    GDALSetMetadataItem(m, "WET_THRESHOLD_M", v, NULL);
    GDALSetMetadataItem(m, "SOURCE", x->o->grids, NULL);
    GDALSetMetadataItem(m, "TIFFTAG_SOFTWARE", "spate-maxfields " SPATE_VERSION, NULL);
}

int mxf_overview_count(size_t nx, size_t ny) {
    size_t side = nx > ny ? nx : ny;
    int n = 0;
    for (size_t f = 2; (side + f - 1) / f >= MXF_OVERVIEW_MIN; f *= 2) n++;
    return n;
}

/* An in-memory dataset of nbands bands of type dt on the grid, with its geotransform and CRS.
 * NULL after log_error naming `path` (the file it is made for). */
static GDALDatasetH mxf_mem(const mxf_ctx *x, int nbands, GDALDataType dt, const char *path) {
    GDALDriverH mem = GDALGetDriverByName("MEM");
    if (!mem) {
        log_error("%s: GDAL has no MEM driver", path);
        return NULL;
    }
    CPLErrorReset();
    GDALDatasetH m = GDALCreate(mem, "", (int)x->g.nx, (int)x->g.ny, nbands, dt, NULL);
    if (!m) {
        log_error("%s: cannot make the raster: %s", path, CPLGetLastErrorMsg());
        return NULL;
    }
    if (GDALSetGeoTransform(m, (double *)x->g.gt) != CE_None ||
        (x->g.crs_wkt[0] && GDALSetProjection(m, x->g.crs_wkt) != CE_None)) {
        log_error("%s: cannot set the grid and CRS: %s", path, CPLGetLastErrorMsg());
        GDALClose(m);
        return NULL;
    }
    return m;
}

/* Writes the in-memory dataset m to `path` with GDAL driver `drv` (CreateCopy with opts) and
 * closes the copy. 0, or -1 after log_error naming the file, the format `what` and GDAL's reason. */
static int mxf_copy(const char *drv, const char *what, const char *path, GDALDatasetH m,
                    char **opts) {
    GDALDriverH d = GDALGetDriverByName(drv);
    if (!d) {
        log_error("%s: GDAL has no %s driver", path, drv);
        return -1;
    }
    CPLErrorReset();
    GDALDatasetH o = GDALCreateCopy(d, path, m, FALSE, opts, NULL, NULL);
    if (o) GDALClose(o);
    if (!o || CPLGetLastErrorType() == CE_Failure) {
        log_error("%s: cannot write %s: %s", path, what, CPLGetLastErrorMsg());
        return -1;
    }
    return 0;
}

/* Stores the band's statistics over its cells with a value (metadata STATISTICS_MINIMUM,
 * _MAXIMUM, _MEAN, _STDDEV, _VALID_PERCENT) on the in-memory band; CreateCopy carries them into
 * the file. A band without a cell with a value gets none (GDAL's refusal is then no error). */
static void mxf_statistics(GDALRasterBandH b) {
    double lo, hi, mean, sd;
    if (GDALComputeRasterStatistics(b, FALSE, &lo, &hi, &mean, &sd, NULL, NULL) != CE_None)
        CPLErrorReset();
}

/* COG creation options of an nx x ny raster (classes: the Byte class raster): DEFLATE (with the
 * floating-point predictor for Float32), 256 x 256 tiles, mxf_overview_count levels, averaged
 * over the cells with a value (the nearest class for classes). Free with CSLDestroy. */
static char **mxf_cog_options(int classes, size_t nx, size_t ny) {
    char n[16];
    snprintf(n, sizeof n, "%d", mxf_overview_count(nx, ny));
    char **o = CSLSetNameValue(NULL, "COMPRESS", "DEFLATE");
    o = CSLSetNameValue(o, "PREDICTOR", classes ? "NO" : "FLOATING_POINT");
    o = CSLSetNameValue(o, "BLOCKSIZE", "256");
    o = CSLSetNameValue(o, "BIGTIFF", "IF_SAFER");
    o = CSLSetNameValue(o, "OVERVIEWS", n[0] == '0' ? "NONE" : "AUTO");
    o = CSLSetNameValue(o, "OVERVIEW_COUNT", n);
    return CSLSetNameValue(o, "OVERVIEW_RESAMPLING", classes ? "NEAREST" : "AVERAGE");
}

/* One raster as a Cloud-Optimized GeoTIFF at `path`, with its metadata, statistics and (for the
 * classes) colour table and class names. 0, or -1 after log_error. */
static int mxf_write_cog(const mxf_ctx *x, const mxf_raster *r, const char *path) {
    GDALDataType dt = r->cls ? GDT_Byte : GDT_Float32;
    GDALDatasetH m = mxf_mem(x, 1, dt, path);
    if (!m) return -1;
    GDALRasterBandH b = GDALGetRasterBand(m, 1);
    void *data = r->cls ? (void *)r->cls : (void *)r->v;
    int nx = (int)x->g.nx, ny = (int)x->g.ny, rc = -1;
    if (GDALRasterIO(b, GF_Write, 0, 0, nx, ny, data, nx, ny, dt, 0, 0) != CE_None ||
        GDALSetRasterNoDataValue(b, r->cls ? MXF_CLASS_NODATA : MXF_NODATA) != CE_None) {
        log_error("%s: cannot set up the raster: %s", path, CPLGetLastErrorMsg());
    } else {
        mxf_metadata(x, m, b, r);
        if (r->cls) mxf_class_style(b);
        mxf_statistics(b);
        char **opts = mxf_cog_options(r->cls != NULL, x->g.nx, x->g.ny);
        rc = mxf_copy("COG", "Cloud-Optimized GeoTIFF", path, m, opts);
        CSLDestroy(opts);
    }
    GDALClose(m);
    return rc;
}

/* The CF metadata of the series dataset m: the time axis as GDAL's netCDF driver's extra
 * dimension (NETCDF_DIM_*: its values are the series times in seconds), its attributes
 * (MXF_SERIES_TIME_UNITS) and the global title, source and comment. 0, or -1 when out of
 * memory. */
static int mxf_series_metadata(const mxf_ctx *x, GDALDatasetH m, const char *title) {
    const grd_set *g = &x->g;
    size_t cap = 32 * g->nt + 8, len = 0;
    char *vals = malloc(cap), def[64], text[600];
    if (!vals) return -1;
    len += (size_t)snprintf(vals, cap, "{");
    for (size_t k = 0; k < g->nt; k++)
        len += (size_t)snprintf(vals + len, cap - len, "%s%.17g", k ? "," : "", g->time[k]);
    snprintf(vals + len, cap - len, "}");
    snprintf(def, sizeof def, "{%zu,6}", g->nt); /* 6 = NC_DOUBLE */
    GDALSetMetadataItem(m, "NETCDF_DIM_EXTRA", "{time}", NULL);
    GDALSetMetadataItem(m, "NETCDF_DIM_time_DEF", def, NULL);
    GDALSetMetadataItem(m, "NETCDF_DIM_time_VALUES", vals, NULL);
    free(vals);
    GDALSetMetadataItem(m, "time#standard_name", "time", NULL);
    GDALSetMetadataItem(m, "time#long_name", "time since the start of the run", NULL);
    GDALSetMetadataItem(m, "time#units", MXF_SERIES_TIME_UNITS, NULL);
    GDALSetMetadataItem(m, "time#calendar", "standard", NULL);
    GDALSetMetadataItem(m, "time#axis", "T", NULL);
    GDALSetMetadataItem(m, "NC_GLOBAL#title", title, NULL);
    snprintf(text, sizeof text, "spate-maxfields %s from %s", SPATE_VERSION, x->o->grids);
    GDALSetMetadataItem(m, "NC_GLOBAL#source", text, NULL);
    /* no '=' in the text: GDAL's netCDF driver cuts an attribute's text there */
    GDALSetMetadataItem(m, "NC_GLOBAL#comment",
                        "time: seconds since the start of the run; the study has no calendar "
                        "date, so the start stands at 1970-01-01 00:00:00. Nodata (-9999): no "
                        "terrain, or no water in the cell at that time.", NULL);
    return 0;
}

/* The depth (q = 0) or |q| (q = 1) series as NetCDF-CF at `path`: one Float32 band per series
 * time (mxf_series_slice), variable depth or q (time, y, x) with units, long_name and _FillValue
 * -9999, the time axis (mxf_series_metadata), x/y and the CRS (grid_mapping) as GDAL's netCDF
 * driver writes them, NetCDF-4 (classic model) with DEFLATE. 0, or -1 after log_error. */
static int mxf_series_nc(const mxf_ctx *x, int q, const char *path) {
    const grd_set *g = &x->g;
    GDALDatasetH m = mxf_mem(x, (int)g->nt, GDT_Float32, path);
    if (!m) return -1;
    float *v = malloc(x->nc * sizeof *v);
    int rc = v ? 0 : -1, nx = (int)g->nx, ny = (int)g->ny;
    if (!v) log_error("%s: out of memory", path);
    for (size_t k = 0; rc == 0 && k < g->nt; k++) {
        char t[40];
        GDALRasterBandH b = GDALGetRasterBand(m, (int)k + 1);
        mxf_series_slice(x, q, k, v);
        if (GDALRasterIO(b, GF_Write, 0, 0, nx, ny, v, nx, ny, GDT_Float32, 0, 0) != CE_None ||
            GDALSetRasterNoDataValue(b, MXF_NODATA) != CE_None) {
            log_error("%s: cannot set up band %zu: %s", path, k + 1, CPLGetLastErrorMsg());
            rc = -1;
        }
        snprintf(t, sizeof t, "%.17g", g->time[k]);
        GDALSetMetadataItem(b, "NETCDF_DIM_time", t, NULL);
        GDALSetMetadataItem(b, "NETCDF_VARNAME", q ? "q" : "depth", NULL);
        GDALSetMetadataItem(b, "units", q ? "m2 s-1" : "m", NULL);
        GDALSetMetadataItem(b, "long_name", q ? "unit discharge |q| (depth-integrated speed)"
                                              : "water depth", NULL);
    }
    free(v);
    if (rc == 0 && mxf_series_metadata(x, m, q ? "spate flood series: unit discharge |q|"
                                               : "spate flood series: water depth") < 0) {
        log_error("%s: out of memory", path);
        rc = -1;
    }
    if (rc == 0) {
        char **opts = CSLSetNameValue(NULL, "FORMAT", "NC4C");
        opts = CSLSetNameValue(opts, "COMPRESS", "DEFLATE");
        opts = CSLSetNameValue(opts, "WRITE_GDAL_HISTORY", "NO");
        rc = mxf_copy("netCDF", "NetCDF", path, m, opts);
        CSLDestroy(opts);
    }
    GDALClose(m);
    return rc;
}

/* series_depth.nc and series_q.nc (mxf_series_nc) added to out at *n, their sizes noted in
 * x->series. Without a series, or with --no-series, none is written and the entries remove the
 * files of an earlier run instead. 0, or -1 after log_error (no tmp file left of this step). */
static int mxf_write_series(mxf_ctx *x, mxf_out *out, size_t *n) {
    static const char *const names[2] = {"series_depth", "series_q"};
    int write = x->o->series && x->g.nt > 0;
    for (int q = 0; q < 2; q++) {
        mxf_out *o = &out[*n];
        snprintf(o->final, sizeof o->final, "%s/%s.nc", x->o->outdir, names[q]);
        o->tmp[0] = '\0';
        o->gdal = 1;
        if (write) {
            struct stat st;
            /* <name>.tmp.nc: GDAL identifies a NetCDF-4 file (an HDF5 file) as NetCDF by its
             * extension, and CreateCopy reopens what it wrote */
            snprintf(o->tmp, sizeof o->tmp, "%s/%s.tmp.nc", x->o->outdir, names[q]);
            if (mxf_series_nc(x, q, o->tmp) < 0) {
                unlink(o->tmp);
                return -1;
            }
            x->series[x->nseries].name = names[q];
            x->series[x->nseries++].bytes = stat(o->tmp, &st) == 0 ? (long long)st.st_size : -1;
        }
        (*n)++;
    }
    return 0;
}

/* The four quicklooks: max depth, max speed, arrival time, hazard class. */
static int mxf_write_pngs(const mxf_ctx *x, mxf_out *out, size_t *n) {
    static const struct {
        const char *name, *title;
        int ramp;
    } looks[] = {
        {"max_depth", "Maximum depth", MXF_RAMP_DEPTH},
        {"max_speed", "Maximum speed", MXF_RAMP_SPEED},
        {"arrival_time", "Flood arrival time", MXF_RAMP_TIME},
        {"hazard_class", "Flood hazard (FD2320)", 0},
    };
    for (size_t k = 0; k < sizeof looks / sizeof looks[0]; k++) {
        const mxf_raster *r = NULL;
        for (size_t j = 0; j < x->nr; j++)
            if (strcmp(x->r[j].name, looks[k].name) == 0) r = &x->r[j];
        if (!r) continue;
        mxf_look l = {.title = looks[k].title, .unit = r->unit, .nx = x->g.nx, .ny = x->g.ny,
                      .cell = x->g.gt[1], .terrain = x->g.field[GRD_TERRAIN_Z], .ramp = looks[k].ramp};
        if (r->cls) {
            l.cls = r->cls;
            l.nclass = MXF_HZ_N;
            l.class_names = mxf_hazard_legend;
            l.class_rgb = mxf_hazard_rgb;
        } else {
            l.v = r->v;
            l.mask = r->mask;
            mxf_range(x, r, &l.vmin, &l.vmax);
        }
        mxf_out *o = &out[*n];
        snprintf(o->final, sizeof o->final, "%s/%s.png", x->o->outdir, r->name);
        snprintf(o->tmp, sizeof o->tmp, "%s.tmp", o->final);
        o->gdal = 0;
        if (mxf_look_write(o->tmp, &l) < 0) {
            unlink(o->tmp);
            return -1;
        }
        (*n)++;
    }
    return 0;
}

/* Every output under its tmp name (rasters, series, quicklooks), then mxf_commit; with GDAL's PAM
 * side-cars off, so that nothing but the files themselves is written. */
static int mxf_write_all(mxf_ctx *x) {
    mxf_out *out = calloc(x->nr + 6, sizeof *out);
    if (!out) {
        log_error("%s: out of memory", x->o->outdir);
        return -1;
    }
    const char *pam = CPLGetThreadLocalConfigOption("GDAL_PAM_ENABLED", NULL);
    char *pam_keep = pam ? CPLStrdup(pam) : NULL;
    CPLSetThreadLocalConfigOption("GDAL_PAM_ENABLED", "NO");
    size_t n = 0;
    int rc = -1;
    for (size_t i = 0; i < x->nr; i++) {
        mxf_out *o = &out[n];
        snprintf(o->final, sizeof o->final, "%s/%s.tif", x->o->outdir, x->r[i].name);
        snprintf(o->tmp, sizeof o->tmp, "%s.tmp", o->final);
        o->gdal = 1;
        if (mxf_write_cog(x, &x->r[i], o->tmp) < 0) {
            mxf_discard(out, n + 1);
            goto done;
        }
        n++;
    }
    if (mxf_write_series(x, out, &n) < 0 || (x->o->png && mxf_write_pngs(x, out, &n) < 0)) {
        mxf_discard(out, n);
        goto done;
    }
    rc = mxf_commit(out, n);
done:
    CPLSetThreadLocalConfigOption("GDAL_PAM_ENABLED", pam_keep);
    CPLFree(pam_keep);
    free(out);
    return rc;
}

/* The output folder: created when missing (with its parents), and it must be writable. */
static int mxf_outdir(const char *dir) {
    char buf[MXF_PATH];
    if (!dir[0] || strlen(dir) > MXF_DIR_MAX) {
        log_error("--outdir '%s': empty or too long", dir);
        return -1;
    }
    strcpy(buf, dir);
    for (char *p = buf + 1;; p++) {
        if (*p != '/' && *p) continue;
        char keep = *p;
        *p = '\0';
        if (mkdir(buf, 0777) < 0 && errno != EEXIST) {
            log_error("%s: cannot create the output folder: %s", buf, strerror(errno));
            return -1;
        }
        *p = keep;
        if (!keep) break;
    }
    struct stat st;
    if (stat(dir, &st) < 0 || !S_ISDIR(st.st_mode)) {
        log_error("%s: not a folder", dir);
        return -1;
    }
    if (access(dir, W_OK) < 0) {
        log_error("%s: cannot write into the output folder: %s", dir, strerror(errno));
        return -1;
    }
    return 0;
}

/* The grid must be addressable by GDAL (int sizes) and, to be a map, carry a CRS GDAL reads. */
static int mxf_check_grid(const mxf_ctx *x) {
    if (x->g.nx > 2147483647u || x->g.ny > 2147483647u) {
        log_error("%s: grid of %zu x %zu cells is too large for GDAL", x->o->grids, x->g.nx, x->g.ny);
        return -1;
    }
    if (!x->g.crs_wkt[0]) {
        log_warn("%s: no CRS (root attribute crs_wkt is empty): the rasters have none", x->o->grids);
        return 0;
    }
    OGRSpatialReferenceH s = OSRNewSpatialReference(NULL);
    char *w = x->g.crs_wkt;
    OGRErr e = OSRImportFromWkt(s, &w);
    const char *name = e == OGRERR_NONE ? OSRGetName(s) : NULL;
    if (e != OGRERR_NONE) log_error("%s: root attribute crs_wkt is not a CRS GDAL reads", x->o->grids);
    else log_info("%s: %zu x %zu cells of %g m, CRS %s, %zu series times, wet depth %g m",
                  x->o->grids, x->g.nx, x->g.ny, x->g.gt[1], name && *name ? name : "(unnamed)",
                  x->g.nt, x->thr);
    OSRDestroySpatialReference(s);
    return e == OGRERR_NONE ? 0 : -1;
}

int mxf_run(const mxf_options *o) {
    mxf_ctx x;
    memset(&x, 0, sizeof x);
    x.o = o;
    x.tunit = mxf_time_unit(o->time_unit);
    if (!(x.tunit > 0)) {
        log_error("--time-unit '%s': expected s, min or h", o->time_unit);
        return -1;
    }
    GDALAllRegister();
    CPLPushErrorHandler(mxf_cpl_handler);
    int rc = -1;
    if (grd_read_file(o->grids, &x.g) < 0) goto out;
    x.nc = x.g.nx * x.g.ny;
    x.area = x.g.gt[1] * -x.g.gt[5];
    x.thr = isfinite(o->threshold) ? o->threshold : x.g.threshold;
    if (mxf_check_grid(&x) < 0 || mxf_check_times(&x) < 0 || mxf_build(&x) < 0) goto out;
    log_info("hazard_rating: %s", x.hazard_note);
    if (mxf_outdir(o->outdir) < 0 || mxf_write_all(&x) < 0) goto out;
    for (size_t i = 0; i < x.nr; i++) mxf_summary(&x, &x.r[i]);
    mxf_series_summary(&x);
    log_info("%zu rasters, %zu series%s -> %s/", x.nr, x.nseries, o->png ? " and 4 quicklooks" : "",
             o->outdir);
    rc = 0;
out:
    mxf_free(&x);
    CPLPopErrorHandler();
    return rc;
}
