/* Flow-rate sections and monitor points of a terrain study, written to
 * run/monitors.h5 (kind "monitors") and run/sections.csv, run/monitors.csv.
 *
 * Sections: [section:NAME] names a vector file of plan lines; the section is the vertical
 * surface over them. Every step, every particle whose plan move from its previous position
 * crosses a segment adds its volume m/rho0, positive when it crosses to the left of the
 * segment's direction; so a particle that crosses and leaves the domain in the same step is
 * still counted. Q = volume crossed during a monitor interval / the interval.
 * Monitors: [outputs] points (and lines, sampled every dx along them): at each monitor time the
 * depth of the flood grid's column holding the point this step (flood_depth_at: the water's
 * volume over the cell's area, with the grids' spray filter and min_particles), the level, the
 * terrain surface of the SA faces at the point (ter_surface_z) plus that depth, and the
 * Shepard-interpolated velocity and pressure at the point's own height when it has one, else
 * half-way up the water column. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "log.h"
#include "textfile.h"
#include "solver.h"
#include "terrain.h"
#include "vector.h"

#define MON_NVAL 6 /* level depth vx vy vz p */
static const char *const mon_val_names[MON_NVAL] = {"level", "depth", "vx", "vy", "vz", "p"};

typedef struct {
    char name[CASE_NAME_MAX];
    double *seg;              /* 4 per segment, local plan coordinates */
    long nseg;
    double lo[2], hi[2];      /* plan bounding box */
    double vol_interval, vol_total;
} mon_section;

struct monitor_state {
    int nsec;
    mon_section *sec;
    size_t np;
    double (*pt)[3];          /* local x, y, z (NaN: mid-depth) */
    double *zt;               /* local terrain surface elevation under each point (NaN: none) */
    char (*label)[128];
    const ter_grid *t;        /* the study's terrain (s->terrain), for depths */
    double *xprev;            /* previous plan position by particle id */
    uint8_t *have_prev;
    double interval, next, last;
    size_t nt, cap;
    double *time, *q, *vol;   /* nt; nt x nsec; nt x nsec */
    double *val;              /* nt x np x MON_NVAL */
};

/* ---------------------------------------------------------------- set-up */

static int mon_read_sections(solver *s, struct monitor_state *m) {
    const case_t *c = &s->cs;
    m->nsec = c->nsections;
    m->sec = calloc((size_t)(m->nsec ? m->nsec : 1), sizeof *m->sec);
    if (!m->sec) return -1;
    for (int k = 0; k < m->nsec; k++) {
        mon_section *sc = &m->sec[k];
        snprintf(sc->name, sizeof sc->name, "%s", c->sections[k].name);
        vec_layer L;
        if (vec_read(c->sections[k].lines, m->t->crs_wkt, &L)) return -1;
        sc->lo[0] = sc->lo[1] = INFINITY;
        sc->hi[0] = sc->hi[1] = -INFINITY;
        for (size_t i = 0; i < L.n; i++) {
            if (L.f[i].type != VEC_LINE) {
                char lab[128];
                vec_label(&L, i, lab, sizeof lab);
                log_error("%s:%d: [section:%s] %s: feature %s is not a line", c->path,
                          c->sections[k].line, sc->name, L.path, lab);
                vec_free(&L);
                return -1;
            }
            double *xy;
            long n = vec_segments(&L, i, &xy);
            if (n < 0) break;
            double *grown = realloc(sc->seg, 4 * (size_t)(sc->nseg + n) * sizeof(double));
            if (!grown) {
                free(xy);
                vec_free(&L);
                return -1;
            }
            sc->seg = grown;
            for (long j = 0; j < 4 * n; j++) {
                double v = xy[j] - m->t->origin[j % 2];
                sc->seg[4 * sc->nseg + j] = v;
                sc->lo[j % 2] = fmin(sc->lo[j % 2], v);
                sc->hi[j % 2] = fmax(sc->hi[j % 2], v);
            }
            sc->nseg += n;
            free(xy);
        }
        vec_free(&L);
        if (sc->nseg == 0) {
            log_error("%s:%d: [section:%s]: no line in %s", c->path, c->sections[k].line, sc->name,
                      c->sections[k].lines);
            return -1;
        }
    }
    return 0;
}

static int mon_add_point(struct monitor_state *m, const char *label, double X, double Y, double Z) {
    double (*pt)[3] = realloc(m->pt, (m->np + 1) * sizeof *pt);
    if (pt) m->pt = pt;
    char (*lab)[128] = pt ? realloc(m->label, (m->np + 1) * sizeof *lab) : NULL;
    if (!lab) return -1;
    m->label = lab;
    m->pt[m->np][0] = X - m->t->origin[0];
    m->pt[m->np][1] = Y - m->t->origin[1];
    m->pt[m->np][2] = Z - m->t->origin[2];
    snprintf(m->label[m->np], sizeof m->label[0], "%s", label);
    m->np++;
    return 0;
}

/* monitor points, and monitor lines sampled every dx (labels "<line>/<k>") */
static int mon_read_points(solver *s, struct monitor_state *m) {
    const case_outputs *o = &s->cs.outputs;
    for (int pass = 0; pass < 2; pass++) {
        const char *path = pass == 0 ? o->points : o->lines;
        if (!path[0]) continue;
        vec_layer L;
        if (vec_read(path, m->t->crs_wkt, &L)) return -1;
        for (size_t i = 0; i < L.n; i++) {
            char lab[128];
            vec_name(&L, i, lab, sizeof lab);
            if (pass == 0) {
                double xyz[3];
                vec_point_xyz(&L, i, xyz);
                if (L.f[i].type != VEC_POINT || mon_add_point(m, lab, xyz[0], xyz[1], xyz[2])) {
                    log_error("%s: feature %s: %s", path, lab,
                              L.f[i].type != VEC_POINT ? "not a point" : "out of memory");
                    vec_free(&L);
                    return -1;
                }
                continue;
            }
            double *xy;
            long n = vec_segments(&L, i, &xy);
            for (long j = 0, k = 0; j < n; j++) {
                const double *sg = xy + 4 * j;
                double len = hypot(sg[2] - sg[0], sg[3] - sg[1]);
                int steps = (int)fmax(1, ceil(len / s->par.dx));
                for (int q = (j == 0 ? 0 : 1); q <= steps; q++, k++) {
                    char name[160];
                    snprintf(name, sizeof name, "%s/%ld", lab, k);
                    double f = (double)q / steps;
                    if (mon_add_point(m, name, sg[0] + f * (sg[2] - sg[0]),
                                      sg[1] + f * (sg[3] - sg[1]), NAN)) {
                        free(xy);
                        vec_free(&L);
                        return -1;
                    }
                }
            }
            free(xy);
        }
        vec_free(&L);
    }
    return 0;
}

/* The terrain surface under every monitor point (local elevations). 0 or -1 (out of memory). */
static int mon_point_terrain(struct monitor_state *m) {
    m->zt = malloc((m->np + 1) * sizeof(double));
    if (!m->zt) return -1;
    for (size_t k = 0; k < m->np; k++)
        m->zt[k] = ter_surface_z(m->t, m->pt[k][0] + m->t->origin[0], m->pt[k][1] + m->t->origin[1]) -
                   m->t->origin[2];
    return 0;
}

int monitor_setup(solver *s) {
    const case_t *c = &s->cs;
    if (!s->terrain || (c->nsections == 0 && !c->outputs.points[0] && !c->outputs.lines[0]))
        return 0;
    struct monitor_state *m = calloc(1, sizeof *m);
    if (!m) return -1;
    s->monitor = m;
    m->t = s->terrain;
    if (mon_read_sections(s, m) || mon_read_points(s, m) || mon_point_terrain(m)) return -1;
    m->xprev = malloc(2 * s->n_ids * sizeof(double));
    m->have_prev = calloc(s->n_ids, 1);
    if (!m->xprev || !m->have_prev) return -1;
    m->interval = c->outputs.monitor_interval;
    m->next = 0;
    log_info("monitors: %d sections, %zu points, every %g s", m->nsec, m->np, m->interval);
    return 0;
}

/* ---------------------------------------------------------------- every step */

/* Does the plan move a -> b cross segment sg? +1 to its left, -1 to its right, 0 not. The
 * half-open tests count a move through a shared vertex of two segments once. */
static int mon_crossing(const double *a, const double *b, const double *sg) {
    double ex = sg[2] - sg[0], ey = sg[3] - sg[1];
    double sa = ex * (a[1] - sg[1]) - ey * (a[0] - sg[0]);
    double sb = ex * (b[1] - sg[1]) - ey * (b[0] - sg[0]);
    if ((sa > 0) == (sb > 0)) return 0; /* same side (a point on the line counts as right) */
    double mx = b[0] - a[0], my = b[1] - a[1];
    double ta = mx * (sg[1] - a[1]) - my * (sg[0] - a[0]);
    double tb = mx * (sg[3] - a[1]) - my * (sg[2] - a[0]);
    if ((ta > 0) == (tb > 0)) return 0;
    return sb > 0 ? 1 : -1;
}

static void mon_count_crossings(solver *s, struct monitor_state *m) {
    const part_set *ps = &s->ps;
    for (size_t i = 0; i < ps->n; i++) {
        int32_t id = ps->id[i];
        double b[2] = {ps->x[0][i], ps->x[1][i]}, *a = m->xprev + 2 * (size_t)id;
        if (!isfinite(b[0]) || !isfinite(b[1])) continue;
        if (m->have_prev[id])
            for (int k = 0; k < m->nsec; k++) {
                mon_section *sc = &m->sec[k];
                if (fmax(a[0], b[0]) < sc->lo[0] || fmin(a[0], b[0]) > sc->hi[0] ||
                    fmax(a[1], b[1]) < sc->lo[1] || fmin(a[1], b[1]) > sc->hi[1])
                    continue;
                for (long j = 0; j < sc->nseg; j++) {
                    int sgn = mon_crossing(a, b, sc->seg + 4 * j);
                    if (sgn) sc->vol_interval += sgn * ps->mass[i] / s->par.rho0;
                }
            }
        a[0] = b[0];
        a[1] = b[1];
        m->have_prev[id] = 1;
    }
}

/* level, depth, velocity and pressure at monitor point k (local coordinates) */
static void mon_sample(const solver *s, const struct monitor_state *m, size_t k, double *out) {
    const part_set *ps = &s->ps;
    const double *p = m->pt[k];
    double zt = m->zt[k], d = flood_depth_at(s, p[0], p[1]);
    for (int v = 0; v < MON_NVAL; v++) out[v] = NAN;
    out[1] = d;
    if (!(d > 0)) return; /* dry, or NaN outside the grids */
    out[0] = zt + d + m->t->origin[2];
    if (!isfinite(p[2]) && !isfinite(zt)) return;
    double z = isfinite(p[2]) ? p[2] : zt + 0.5 * d;
    double sw = 0, sv[3] = {0, 0, 0}, sp = 0;
    for (size_t i = 0; i < ps->n; i++) {
        double r2 = 0, dd[3] = {ps->x[0][i] - p[0], ps->x[1][i] - p[1], ps->x[2][i] - z};
        for (int a = 0; a < 3; a++) r2 += dd[a] * dd[a];
        if (r2 >= s->par.R * s->par.R) continue;
        double w = kern_w(&s->par.k, sqrt(r2)) * ps->mass[i] / ps->rho[i];
        sw += w;
        for (int a = 0; a < 3; a++) sv[a] += w * ps->v[a][i];
        sp += w * ps->p[i];
    }
    if (sw > 0) {
        for (int a = 0; a < 3; a++) out[2 + a] = sv[a] / sw;
        out[5] = sp / sw;
    }
}

/* room for `need` records in the series */
static int mon_reserve(struct monitor_state *m, size_t need) {
    if (need > m->cap) {
        size_t cap = m->cap ? 2 * m->cap : 64;
        if (cap < need) cap = need;
        double *t = realloc(m->time, cap * sizeof(double));
        if (t) m->time = t;
        double *q = t ? realloc(m->q, cap * (size_t)(m->nsec + 1) * sizeof(double)) : NULL;
        if (q) m->q = q;
        double *v = q ? realloc(m->vol, cap * (size_t)(m->nsec + 1) * sizeof(double)) : NULL;
        if (v) m->vol = v;
        double *pv = v ? realloc(m->val, cap * (m->np + 1) * MON_NVAL * sizeof(double)) : NULL;
        if (!pv) {
            log_error("out of memory for the monitor series");
            return -1;
        }
        m->val = pv;
        m->cap = cap;
    }
    return 0;
}

static int mon_record(solver *s, struct monitor_state *m) {
    if (mon_reserve(m, m->nt + 1)) return -1;
    double span = s->t - m->last;
    for (int k = 0; k < m->nsec; k++) {
        mon_section *sc = &m->sec[k];
        sc->vol_total += sc->vol_interval;
        m->q[m->nt * m->nsec + k] = span > 0 ? sc->vol_interval / span : 0;
        m->vol[m->nt * m->nsec + k] = sc->vol_total;
        sc->vol_interval = 0;
    }
    for (size_t k = 0; k < m->np; k++) mon_sample(s, m, k, m->val + (m->nt * m->np + k) * MON_NVAL);
    m->time[m->nt++] = s->t;
    m->last = s->t;
    return 0;
}

int monitor_step(solver *s) {
    struct monitor_state *m = s->monitor;
    if (!m) return 0;
    if (m->nsec) mon_count_crossings(s, m);
    if (s->t < m->next - 1e-9 * s->cs.t_end) return 0;
    while (m->next <= s->t + 1e-9 * s->cs.t_end) m->next += m->interval;
    return mon_record(s, m);
}

/* ---------------------------------------------------------------- output */

static int mon_write_csv(const solver *s, const struct monitor_state *m) {
    char path[1100], tmp[1110];
    for (int which = 0; which < 2; which++) {
        if (which == 0 ? m->nsec == 0 : m->np == 0) continue;
        snprintf(path, sizeof path, "%s/%s", s->run_dir, which == 0 ? "sections.csv" : "monitors.csv");
        FILE *f = txt_open(path, tmp, sizeof tmp);
        if (!f) return -1;
        if (which == 0) {
            fprintf(f, "time_s");
            for (int k = 0; k < m->nsec; k++)
                fprintf(f, ",%s_Q_m3s,%s_volume_m3", m->sec[k].name, m->sec[k].name);
            fputc('\n', f);
            for (size_t t = 0; t < m->nt; t++) {
                fprintf(f, "%.6g", m->time[t]);
                for (int k = 0; k < m->nsec; k++)
                    fprintf(f, ",%.6g,%.6g", m->q[t * m->nsec + k], m->vol[t * m->nsec + k]);
                fputc('\n', f);
            }
        } else {
            fprintf(f, "time_s,id,x,y,level_m,depth_m,vx,vy,vz,p_pa\n");
            for (size_t t = 0; t < m->nt; t++)
                for (size_t k = 0; k < m->np; k++) {
                    const double *v = m->val + (t * m->np + k) * MON_NVAL;
                    fprintf(f, "%.6g,%s,%.3f,%.3f", m->time[t], m->label[k],
                            m->pt[k][0] + m->t->origin[0], m->pt[k][1] + m->t->origin[1]);
                    for (int q = 0; q < MON_NVAL; q++) {
                        if (isnan(v[q])) fputs(",", f);
                        else fprintf(f, ",%.6g", v[q]);
                    }
                    fputc('\n', f);
                }
        }
        if (txt_commit(f, tmp, path)) return -1;
    }
    return 0;
}

int monitor_write(solver *s) {
    struct monitor_state *m = s->monitor;
    if (!m) return 0;
    char path[1100], inputs[2048] = "";
    snprintf(path, sizeof path, "%s/monitors.h5", s->run_dir);
    h5f_input_line(inputs, sizeof inputs, "case", s->case_path);
    h5f_meta meta = {m->t->crs_wkt, {m->t->origin[0], m->t->origin[1], m->t->origin[2]}, inputs};
    h5f_writer w;
    if (h5f_create(&w, path, "monitors", 1, &meta)) return -1;
    int rc = h5f_write_f64(w.file, "monitors/time", m->time, m->nt);
    /* what a restart needs beyond the series: volumes crossed since the last record */
    double *pend = malloc((size_t)(m->nsec + 1) * sizeof(double)), st[2] = {m->last, m->next};
    for (int k = 0; pend && k < m->nsec; k++) pend[k] = m->sec[k].vol_interval;
    if (!rc) rc = !pend || (m->nsec && h5f_attr_set_f64(w.file, "monitors/time", "pending_volume",
                                                        pend, (size_t)m->nsec)) ||
                  h5f_attr_set_f64(w.file, "monitors/time", "last_next", st, 2);
    free(pend);
    char name[200];
    for (int k = 0; k < m->nsec && !rc; k++) {
        double *q = malloc((m->nt + 1) * sizeof(double)), *v = malloc((m->nt + 1) * sizeof(double));
        for (size_t t = 0; q && v && t < m->nt; t++) {
            q[t] = m->q[t * m->nsec + k];
            v[t] = m->vol[t * m->nsec + k];
        }
        snprintf(name, sizeof name, "monitors/sections/%s/Q", m->sec[k].name);
        rc = !q || !v || h5f_write_f64(w.file, name, q, m->nt);
        snprintf(name, sizeof name, "monitors/sections/%s/volume", m->sec[k].name);
        if (!rc) rc = h5f_write_f64(w.file, name, v, m->nt);
        free(q);
        free(v);
    }
    if (!rc && m->np) {
        double *xy = malloc(2 * m->np * sizeof(double)), *col = malloc(((m->nt + 1) * m->np + 1) * sizeof(double));
        char *names = calloc(m->np, 130);
        rc = !xy || !col || !names;
        for (size_t k = 0; !rc && k < m->np; k++) {
            xy[2 * k] = m->pt[k][0] + m->t->origin[0];
            xy[2 * k + 1] = m->pt[k][1] + m->t->origin[1];
            strcat(names, m->label[k]);
            strcat(names, "\n");
        }
        for (size_t k = 0; !rc && k < m->np; k++) col[k] = m->zt[k] + m->t->origin[2];
        if (!rc) rc = h5f_write_f64_2d(w.file, "monitors/points/xy", xy, m->np, 2) ||
                      h5f_attr_set_str(w.file, "monitors/points", "names", names) ||
                      h5f_write_f64(w.file, "monitors/points/terrain_z", col, m->np) ||
                      h5f_attr_set_f64(w.file, "monitors/points", "interval", &m->interval, 1);
        for (int q = 0; !rc && q < MON_NVAL; q++) {
            for (size_t t = 0; t < m->nt; t++)
                for (size_t k = 0; k < m->np; k++)
                    col[t * m->np + k] = m->val[(t * m->np + k) * MON_NVAL + q];
            snprintf(name, sizeof name, "monitors/points/%s", mon_val_names[q]);
            rc = h5f_write_f64_2d(w.file, name, col, m->nt, m->np);
        }
        free(xy);
        free(col);
        free(names);
    }
    if (rc) {
        h5f_abort(&w);
        return -1;
    }
    return h5f_commit(&w) || mon_write_csv(s, m);
}

/* Reloads run/monitors.h5 after a restart: the series up to the checkpoint time (the file was
 * written with the checkpoint), the volumes pending since the last record, and the previous
 * positions (the checkpoint's). */
int monitor_restart(solver *s) {
    struct monitor_state *m = s->monitor;
    if (!m) return 0;
    char path[1100], name[200];
    snprintf(path, sizeof path, "%s/monitors.h5", s->run_dir);
    hid_t f = h5f_open(path, "monitors", 1);
    if (f < 0) return -1;
    size_t nt = 0, n;
    double *time = NULL, st[2];
    int rc = h5f_read_f64(f, "monitors/time", &time, &nt) ||
             h5f_attr_get_f64(f, "monitors/time", "last_next", st, 2);
    double *pend = malloc((size_t)(m->nsec + 1) * sizeof(double));
    if (!rc) rc = !pend || (m->nsec && h5f_attr_get_f64(f, "monitors/time", "pending_volume", pend,
                                                        (size_t)m->nsec));
    if (!rc) rc = mon_reserve(m, nt);
    m->nt = rc ? 0 : nt;
    if (!rc) memcpy(m->time, time, nt * sizeof(double));
    for (int k = 0; !rc && k < m->nsec; k++) {
        double *q = NULL, *v = NULL;
        snprintf(name, sizeof name, "monitors/sections/%s/Q", m->sec[k].name);
        rc = h5f_read_f64(f, name, &q, &n) || n != nt;
        snprintf(name, sizeof name, "monitors/sections/%s/volume", m->sec[k].name);
        if (!rc) rc = h5f_read_f64(f, name, &v, &n) || n != nt;
        for (size_t t = 0; !rc && t < nt; t++) {
            m->q[t * m->nsec + k] = q[t];
            m->vol[t * m->nsec + k] = v[t];
        }
        m->sec[k].vol_total = !rc && nt ? v[nt - 1] : 0;
        m->sec[k].vol_interval = pend[k];
        free(q);
        free(v);
    }
    for (int q = 0; !rc && m->np && q < MON_NVAL; q++) {
        double *col = NULL;
        size_t rows, cols;
        snprintf(name, sizeof name, "monitors/points/%s", mon_val_names[q]);
        rc = h5f_read_f64_2d(f, name, &col, &rows, &cols) || rows != nt || cols != m->np;
        for (size_t t = 0; !rc && t < nt; t++)
            for (size_t k = 0; k < m->np; k++)
                m->val[(t * m->np + k) * MON_NVAL + q] = col[t * m->np + k];
        free(col);
    }
    h5f_close(f);
    free(time);
    free(pend);
    if (rc) {
        log_error("%s: the monitors do not match the case (sections or points changed?)", path);
        return -1;
    }
    m->last = st[0];
    m->next = st[1];
    for (size_t i = 0; i < s->ps.n; i++) {
        int32_t id = s->ps.id[i];
        m->xprev[2 * (size_t)id] = s->ps.x[0][i];
        m->xprev[2 * (size_t)id + 1] = s->ps.x[1][i];
        m->have_prev[id] = 1;
    }
    return 0;
}

void monitor_free(solver *s) {
    struct monitor_state *m = s->monitor;
    if (!m) return;
    for (int k = 0; k < m->nsec; k++) free(m->sec[k].seg);
    free(m->sec);
    free(m->pt);
    free(m->zt);
    free(m->label);
    free(m->xprev);
    free(m->have_prev);
    free(m->time);
    free(m->q);
    free(m->vol);
    free(m->val);
    free(m);
    s->monitor = NULL;
}
