/* spate-points: arrival time and maximum water level at points (see points.h). */
#include "points.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "../../common/h5f.h"
#include "../../common/log.h"
#include "../../common/textfile.h"

/* A point feature matches a monitor point this close (m): the solver stores what it read. */
#define PTS_MATCH_TOL 1e-3

/* Reads dataset `name` (nt x np) of the open monitors file into *out, checking its shape. */
static int pts_read_values(hid_t f, const pts_series *m, const char *name, double **out) {
    size_t rows = 0, cols = 0;
    if (h5f_read_f64_2d(f, name, out, &rows, &cols)) return -1;
    if (rows != m->nt || cols != m->np) {
        log_error("%s: %s is %zu x %zu, expected %zu times x %zu points", m->path, name, rows,
                  cols, m->nt, m->np);
        return -1;
    }
    return 0;
}

int pts_read_monitors(const char *run_dir, pts_series *m) {
    memset(m, 0, sizeof *m);
    snprintf(m->path, sizeof m->path, "%s/monitors.h5", run_dir);
    if (access(m->path, F_OK) != 0) {
        log_error("%s: no monitor series: run spate-solve with the points as [outputs] points",
                  m->path);
        return -1;
    }
    hid_t f = h5f_open(m->path, "monitors", 1);
    if (f < 0) return -1;
    size_t n = 0, rows = 0, cols = 0;
    int rc = h5f_attr_get_str(f, ".", "crs_wkt", &m->crs_wkt) ||
             h5f_read_f64(f, "monitors/time", &m->time, &m->nt);
    if (!rc && !h5f_exists(f, "monitors/points/xy")) {
        log_error("%s: no monitor points (the case has no [outputs] points)", m->path);
        rc = -1;
    }
    if (!rc) rc = h5f_read_f64_2d(f, "monitors/points/xy", &m->xy, &rows, &cols) || cols != 2;
    m->np = rows;
    if (!rc) rc = h5f_read_f64(f, "monitors/points/terrain_z", &m->zt, &n) ||
                  h5f_attr_get_f64(f, "monitors/points", "interval", &m->interval, 1);
    if (!rc && n != m->np) {
        log_error("%s: monitors/points/terrain_z has %zu values for %zu points", m->path, n, m->np);
        rc = -1;
    }
    if (!rc) rc = pts_read_values(f, m, "monitors/points/depth", &m->depth) ||
                  pts_read_values(f, m, "monitors/points/level", &m->level);
    h5f_close(f);
    if (rc) pts_series_free(m);
    return rc ? -1 : 0;
}

void pts_series_free(pts_series *m) {
    free(m->time);
    free(m->xy);
    free(m->zt);
    free(m->depth);
    free(m->level);
    free(m->crs_wkt);
    m->time = m->xy = m->zt = m->depth = m->level = NULL;
    m->crs_wkt = NULL;
}

/* The monitor point at map (X, Y), or -1. */
static long pts_find(const pts_series *m, double X, double Y) {
    for (size_t k = 0; k < m->np; k++)
        if (fabs(m->xy[2 * k] - X) <= PTS_MATCH_TOL && fabs(m->xy[2 * k + 1] - Y) <= PTS_MATCH_TOL)
            return (long)k;
    return -1;
}

/* Arrival, maxima of monitor point k's series into q. */
static void pts_series_stats(const pts_series *m, size_t k, double threshold, pts_result *q) {
    q->arrival = q->max_level = q->t_max = NAN;
    q->max_depth = 0;
    double dprev = 0, tprev = 0;
    for (size_t t = 0; t < m->nt; t++) {
        double d = m->depth[t * m->np + k], lv = m->level[t * m->np + k], tt = m->time[t];
        if (!isnan(lv) && !(lv <= q->max_level)) q->max_level = lv;
        if (d > q->max_depth) {
            q->max_depth = d;
            q->t_max = tt;
        }
        if (isnan(q->arrival) && d >= threshold)
            q->arrival = t == 0 ? tt : tprev + (threshold - dprev) / (d - dprev) * (tt - tprev);
        dprev = isnan(d) ? 0 : d;
        tprev = tt;
    }
}

int pts_compute(const pts_series *m, const vec_layer *L, double threshold, pts_result *res) {
    for (size_t k = 0; k < L->n; k++) {
        pts_result *q = &res[k];
        memset(q, 0, sizeof *q);
        vec_name(L, k, q->label, sizeof q->label);
        if (L->f[k].type != VEC_POINT) {
            char lab[128];
            vec_label(L, k, lab, sizeof lab);
            log_error("%s: feature %s is not a point", L->path, lab);
            return -1;
        }
        double env[4];
        vec_envelope(L, k, env);
        q->X = env[0];
        q->Y = env[2];
        long j = pts_find(m, q->X, q->Y);
        if (j < 0) {
            log_error("%s: point %s at %.3f %.3f is not a monitor point of %s: name this file as "
                      "[outputs] points in the case and rerun spate-solve",
                      L->path, q->label, q->X, q->Y, m->path);
            return -1;
        }
        q->zt = m->zt[j];
        if (isnan(q->zt))
            log_warn("%s: point %s at %.3f %.3f is outside the terrain", L->path, q->label, q->X,
                     q->Y);
        pts_series_stats(m, (size_t)j, threshold, q);
    }
    return 0;
}

static void pts_num(FILE *f, double v, const char *fmt) {
    if (isnan(v)) fputs("", f);
    else fprintf(f, fmt, v);
}

int pts_write_csv(const char *path, const pts_result *res, size_t n, double threshold,
                  const pts_series *m) {
    char tmp[1100];
    FILE *f = txt_open(path, tmp, sizeof tmp);
    if (!f) return -1;
    fprintf(f, "# spate-points: %zu monitor samples every %g s (%s); arrival = when the depth "
               "reaches %g m, interpolated between samples; empty = never reached\n",
            m->nt, m->interval, m->path, threshold);
    fprintf(f, "id,x,y,terrain_z_m,arrival_s,max_level_m,max_depth_m,time_of_max_depth_s\n");
    for (size_t k = 0; k < n; k++) {
        const pts_result *q = &res[k];
        fprintf(f, "%s,%.3f,%.3f,", q->label, q->X, q->Y);
        pts_num(f, q->zt, "%.3f");
        fputc(',', f);
        pts_num(f, q->arrival, "%.3f");
        fputc(',', f);
        pts_num(f, q->max_level, "%.3f");
        fprintf(f, ",%.3f,", q->max_depth);
        pts_num(f, q->t_max, "%.3f");
        fputc('\n', f);
    }
    return txt_commit(f, tmp, path);
}
