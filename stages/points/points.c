/* spate-points: arrival time and maximum water level at points (see points.h). */
#include "points.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../common/log.h"
#include "../../common/part.h"

/* Terrain elevation at map (X, Y): bilinear between the four surrounding cell centres, NaN if
 * any of them has no data or the point is outside the centres' hull. */
static double pts_terrain_z(const ter_grid *t, double X, double Y) {
    double fc = (X - t->gt[0]) / t->gt[1] - 0.5, fr = (Y - t->gt[3]) / t->gt[5] - 0.5;
    if (fc < 0 || fr < 0 || fc > (double)t->nx - 1 || fr > (double)t->ny - 1) return NAN;
    if (t->nx < 2 || t->ny < 2) return t->z[0];
    size_t c0 = (size_t)fc, r0 = (size_t)fr;
    if (c0 + 1 >= t->nx) c0 = t->nx - 2; /* on the last centre: interpolate from the left */
    if (r0 + 1 >= t->ny) r0 = t->ny - 2;
    double u = fc - (double)c0, v = fr - (double)r0;
    const double *z = t->z;
    size_t nx = t->nx;
    return (1 - v) * ((1 - u) * z[r0 * nx + c0] + u * z[r0 * nx + c0 + 1]) +
           v * ((1 - u) * z[(r0 + 1) * nx + c0] + u * z[(r0 + 1) * nx + c0 + 1]);
}

static int pts_cmp_name(const void *a, const void *b) {
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* The snapshot file names of run_dir, sorted (snap_00000.h5, ...); *n of them, malloc'ed. */
static char **pts_list_snapshots(const char *run_dir, size_t *n) {
    *n = 0;
    DIR *d = opendir(run_dir);
    if (!d) {
        log_error("%s: cannot open the run directory: %s", run_dir, strerror(errno));
        return NULL;
    }
    char **names = NULL;
    size_t cap = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        size_t l = strlen(e->d_name);
        if (strncmp(e->d_name, "snap_", 5) || l < 9 || strcmp(e->d_name + l - 3, ".h5")) continue;
        if (*n == cap) {
            cap = cap ? 2 * cap : 64;
            char **nn = realloc(names, cap * sizeof *nn);
            if (!nn) break;
            names = nn;
        }
        names[(*n)++] = strdup(e->d_name);
    }
    closedir(d);
    if (*n) qsort(names, *n, sizeof *names, pts_cmp_name);
    return names;
}

/* One snapshot: updates every point's arrival, maxima. */
static int pts_snapshot(const char *path, const ter_grid *t, double threshold, pts_result *res,
                        size_t np) {
    hid_t f = h5f_open(path, "snapshot", 1);
    if (f < 0) return -1;
    part_set ps;
    double time = 0;
    if (part_read_group(f, path, &ps) || h5f_attr_get_f64(f, ".", "time", &time, 1)) {
        h5f_close(f);
        return -1;
    }
    h5f_close(f);
    double r2 = ps.h * ps.h, half = 0.5 * ps.dx;
    for (size_t k = 0; k < np; k++) {
        pts_result *q = &res[k];
        double x = q->X - t->origin[0], y = q->Y - t->origin[1], top = -INFINITY;
        for (size_t i = 0; i < ps.n; i++) {
            double dxp = ps.x[0][i] - x, dyp = ps.x[1][i] - y;
            if (dxp * dxp + dyp * dyp <= r2) top = fmax(top, ps.x[2][i] + half);
        }
        if (!isfinite(top) || !isfinite(q->zt)) continue;
        double level = top + t->origin[2], depth = fmax(level - q->zt, 0);
        if (isnan(q->max_level) || level > q->max_level) q->max_level = level;
        if (depth > q->max_depth) {
            q->max_depth = depth;
            q->t_max = time;
        }
        if (isnan(q->arrival) && depth >= threshold) q->arrival = time;
    }
    part_free(&ps);
    return 0;
}

long pts_compute(const char *run_dir, const ter_grid *t, const vec_layer *L, double threshold,
                 pts_result *res) {
    for (size_t k = 0; k < L->n; k++) {
        if (L->f[k].type != VEC_POINT) {
            char lab[128];
            vec_label(L, k, lab, sizeof lab);
            log_error("%s: feature %s is not a point", L->path, lab);
            return -1;
        }
        pts_result *q = &res[k];
        memset(q, 0, sizeof *q);
        vec_name(L, k, q->label, sizeof q->label);
        double env[4];
        vec_envelope(L, k, env);
        q->X = env[0];
        q->Y = env[2];
        q->zt = pts_terrain_z(t, q->X, q->Y);
        if (isnan(q->zt))
            log_warn("%s: point %s at %.3f %.3f is outside the terrain", L->path, q->label, q->X,
                     q->Y);
        q->arrival = q->max_level = q->t_max = NAN;
        q->max_depth = 0;
    }
    size_t ns = 0;
    char **names = pts_list_snapshots(run_dir, &ns);
    long rc = (long)ns;
    if (names && ns == 0) {
        log_error("%s: no snapshot (snap_*.h5): run spate-solve first", run_dir);
        rc = -1;
    }
    if (!names && ns == 0) rc = -1;
    for (size_t s = 0; s < ns; s++) {
        char path[2048];
        snprintf(path, sizeof path, "%s/%s", run_dir, names[s]);
        if (rc >= 0 && pts_snapshot(path, t, threshold, res, L->n)) rc = -1;
        free(names[s]);
    }
    free(names);
    return rc;
}

static void pts_num(FILE *f, double v, const char *fmt) {
    if (isnan(v)) fputs("", f);
    else fprintf(f, fmt, v);
}

int pts_write_csv(const char *path, const pts_result *res, size_t n, double threshold,
                  long nsnap) {
    char tmp[1100];
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    FILE *f = fopen(tmp, "w");
    if (!f) {
        log_error("%s: cannot write: %s", tmp, strerror(errno));
        return -1;
    }
    fprintf(f, "# spate-points: %ld snapshots; arrival = first snapshot with depth >= %g m; "
               "empty = never reached\n", nsnap, threshold);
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
    if (fclose(f) || rename(tmp, path)) {
        log_error("%s: cannot write: %s", path, strerror(errno));
        remove(tmp);
        return -1;
    }
    return 0;
}
