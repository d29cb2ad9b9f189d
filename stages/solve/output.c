/* Solver outputs: snapshots (run/snap_NNNNN.h5, kind "snapshot"), the ParaView indexes
 * run/particles.xdmf and run/boundary.xdmf, and the checkpoint run/checkpoint.h5 (kind "checkpoint") that
 * --restart resumes from. Every file is written atomically (tmp + rename). */
#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "log.h"
#include "textfile.h"
#include "wall.h"

#define OUT_SNAPSHOT_VERSION 1

static void out_meta(const solver *s, h5f_meta *m, char *inputs, size_t cap) {
    memset(m, 0, sizeof *m);
    inputs[0] = 0;
    h5f_input_line(inputs, cap, "case", s->case_path);
    h5f_input_line(inputs, cap, "particles", s->part_path);
    h5f_input_line(inputs, cap, "boundary", s->bnd_path);
    m->inputs = inputs;
    m->crs_wkt = s->crs_wkt;
    memcpy(m->origin, s->origin, sizeof m->origin);
}

static int out_state_attrs(hid_t f, const solver *s) {
    double t = s->t;
    int64_t step = s->step;
    return h5f_attr_set_f64(f, ".", "time", &t, 1) || h5f_attr_set_i64(f, ".", "step", &step, 1);
}

/* The physical constants a checkpoint was written with (attribute "physics" of /solver/scalars:
 * rho0, c0, the kernel's h; dx is the particles' own attribute); a restart continues the
 * same run, so none may change. */
enum { OUT_PHYS_RHO0, OUT_PHYS_C0, OUT_PHYS_H, OUT_PHYS_N };
static const char *const out_phys_name[OUT_PHYS_N] = {"rho0 (kg/m3)", "c0 (m/s)", "h (m)"};

static void out_physics(const solver *s, double ph[OUT_PHYS_N]) {
    ph[OUT_PHYS_RHO0] = s->par.rho0;
    ph[OUT_PHYS_C0] = s->par.c0;
    ph[OUT_PHYS_H] = s->par.h;
}

int out_snapshot(solver *s) {
    char path[1100], inputs[4096];
    snprintf(path, sizeof path, "%s/snap_%05d.h5", s->run_dir, s->snap_count);
    h5f_meta m;
    out_meta(s, &m, inputs, sizeof inputs);
    h5f_writer w;
    if (h5f_create(&w, path, "snapshot", OUT_SNAPSHOT_VERSION, &m)) return -1;
    if (part_write_group(w.file, &s->ps) || out_state_attrs(w.file, s)) {
        h5f_abort(&w);
        return -1;
    }
    if (h5f_commit(&w)) return -1;
    double *st = realloc(s->snap_times, (s->snap_count + 1) * sizeof(double));
    if (st) s->snap_times = st;
    double *sn = st ? realloc(s->snap_n, (s->snap_count + 1) * sizeof(double)) : NULL;
    if (!sn) {
        log_error("out of memory");
        return -1;
    }
    s->snap_n = sn;
    s->snap_n[s->snap_count] = (double)s->ps.n;
    s->snap_times[s->snap_count++] = s->t;
    return out_write_xdmf(s);
}

/* The path of file `target` relative to folder `dir` (both existing) into buf: "../boundary.h5"
 * for run/ and boundary.h5. 0, or -1 when a path cannot be resolved or does not fit. */
static int out_relative_path(const char *dir, const char *target, char *buf, size_t cap) {
    char d[PATH_MAX], t[PATH_MAX];
    if (!realpath(dir, d) || !realpath(target, t)) return -1;
    size_t common = 0; /* length of the shared leading folders, up to a '/' */
    for (size_t i = 0; d[i] && d[i] == t[i]; i++)
        if (d[i + 1] == 0 || d[i + 1] == '/') common = i + 1;
    if (t[common] != '/') return -1; /* cannot happen for a file below "/" */
    buf[0] = 0;
    size_t len = 0;
    for (const char *p = d + common; *p; p++)
        if (*p == '/') {
            if (len + 3 >= cap) return -1;
            memcpy(buf + len, "../", 4);
            len += 3;
        }
    return snprintf(buf + len, cap - len, "%s", t + common + 1) < (int)(cap - len) ? 0 : -1;
}

/* run/boundary.xdmf: the frontiers of boundary.h5 for ParaView, in the particles' local
 * coordinates (boundary_write_xdmf). A boundary file without /boundary/xdmf_topology (written
 * before it existed) gets a warning and no index; 0, or -1 after log_error. */
int out_write_boundary_xdmf(solver *s) {
    char path[1100], ref[PATH_MAX];
    snprintf(path, sizeof path, "%s/boundary.xdmf", s->run_dir);
    if (!s->bnd.has_xdmf_topology) {
        log_warn("%s: no /boundary/xdmf_topology (an older file: rerun its stage): %s not written",
                 s->bnd_path, path);
        return 0;
    }
    if (out_relative_path(s->run_dir, s->bnd_path, ref, sizeof ref)) {
        log_error("%s: cannot name %s relative to %s: %s", path, s->bnd_path, s->run_dir,
                  strerror(errno));
        return -1;
    }
    return boundary_write_xdmf(path, ref, &s->bnd, s->origin);
}

/* XDMF 3 temporal collection: one Polyvertex grid per snapshot, with velocity as a vector
 * (JOIN of vx vy vz), pressure, density and id; the study's map origin as an Information. */
int out_write_xdmf(solver *s) {
    char path[1100], tmp[1110];
    snprintf(path, sizeof path, "%s/particles.xdmf", s->run_dir);
    FILE *f = txt_open(path, tmp, sizeof tmp);
    if (!f) return -1;
    fprintf(f, "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
               "  <Information Name=\"origin\" Value=\"%.17g %.17g %.17g\"/>\n"
               "  <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n",
            s->origin[0], s->origin[1], s->origin[2]);
    for (int k = 0; k < s->snap_count; k++) {
        size_t n = (size_t)s->snap_n[k];
        char h5[64];
        snprintf(h5, sizeof h5, "snap_%05d.h5", k);
        fprintf(f, "   <Grid Name=\"t%05d\" GridType=\"Uniform\">\n    <Time Value=\"%.9g\"/>\n", k,
                s->snap_times[k]);
        fprintf(f, "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"%zu\"/>\n", n);
        fprintf(f, "    <Geometry GeometryType=\"X_Y_Z\">\n");
        const char *xyz[3] = {"x", "y", "z"};
        for (int a = 0; a < 3; a++)
            fprintf(f, "     <DataItem Dimensions=\"%zu\" NumberType=\"Float\" Precision=\"8\" "
                       "Format=\"HDF\">%s:/particles/%s</DataItem>\n", n, h5, xyz[a]);
        fprintf(f, "    </Geometry>\n");
        fprintf(f, "    <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n"
                   "     <DataItem ItemType=\"Function\" Function=\"JOIN($0, $1, $2)\" "
                   "Dimensions=\"%zu 3\">\n", n);
        const char *vel[3] = {"vx", "vy", "vz"};
        for (int a = 0; a < 3; a++)
            fprintf(f, "      <DataItem Dimensions=\"%zu\" NumberType=\"Float\" Precision=\"8\" "
                       "Format=\"HDF\">%s:/particles/%s</DataItem>\n", n, h5, vel[a]);
        fprintf(f, "     </DataItem>\n    </Attribute>\n");
        const char *sc[3] = {"p", "rho", "mass"};
        for (int a = 0; a < 3; a++)
            fprintf(f, "    <Attribute Name=\"%s\" AttributeType=\"Scalar\" Center=\"Node\">\n"
                       "     <DataItem Dimensions=\"%zu\" NumberType=\"Float\" Precision=\"8\" "
                       "Format=\"HDF\">%s:/particles/%s</DataItem>\n    </Attribute>\n",
                    sc[a], n, h5, sc[a]);
        fprintf(f, "    <Attribute Name=\"id\" AttributeType=\"Scalar\" Center=\"Node\">\n"
                   "     <DataItem Dimensions=\"%zu\" NumberType=\"Int\" Precision=\"4\" "
                   "Format=\"HDF\">%s:/particles/id</DataItem>\n    </Attribute>\n",
                n, h5);
        fprintf(f, "   </Grid>\n");
    }
    fprintf(f, "  </Grid>\n </Domain>\n</Xdmf>\n");
    return txt_commit(f, tmp, path);
}

/* Checkpoint: the particle arrays in their current (sorted) order plus the integrator's
 * scalars, and each slot's cell in the last sort (cells_resume); a restart from it continues
 * bit for bit like the uninterrupted run. */
int out_checkpoint(solver *s) {
    char path[1100], inputs[4096];
    snprintf(path, sizeof path, "%s/checkpoint.h5", s->run_dir);
    h5f_meta m;
    out_meta(s, &m, inputs, sizeof inputs);
    h5f_writer w;
    if (h5f_create(&w, path, "checkpoint", SOL_CHECKPOINT_VERSION, &m)) return -1;
    double d[6] = {s->dt, s->dt_prev, s->next_out, s->next_ckpt, s->stats.pstep_total,
                   s->stats.outflow_volume};
    int64_t iv[4] = {s->first_step, s->snap_count, s->stats.reflections, s->stats.outflow_count};
    int rc = part_write_group(w.file, &s->ps) || out_state_attrs(w.file, s) ||
             h5f_write_f64(w.file, "solver/scalars", d, 6) ||
             h5f_write_f64(w.file, "solver/snap_times", s->snap_times, s->snap_count) ||
             h5f_write_f64(w.file, "solver/snap_n", s->snap_n, s->snap_count) ||
             h5f_attr_set_i64(w.file, "solver/scalars", "flags", iv, 4);
    int64_t nid = (int64_t)s->n_ids;
    if (!rc) rc = h5f_attr_set_i64(w.file, "solver/scalars", "initial_particles", &nid, 1);
    double ph[OUT_PHYS_N];
    out_physics(s, ph);
    if (!rc) rc = h5f_attr_set_f64(w.file, "solver/scalars", "physics", ph, OUT_PHYS_N);
    /* the cells of the last sort, per slot, which the next one moves the particles from */
    if (!rc && s->grid.cell_of && s->grid.act_n == s->ps.n && s->ps.n > 0)
        rc = h5f_write_i32(w.file, "solver/cells", (const int32_t *)s->grid.cell_of, s->ps.n);
    if (!rc) rc = wall_of(s)->checkpoint(s, w.file); /* the boundary method's own state */
    if (!rc) rc = inout_checkpoint(s, w.file);        /* the inlets' and outlets' */
    if (rc) {
        h5f_abort(&w);
        return -1;
    }
    return h5f_commit(&w);
}

/* 0 when the checkpoint f (at path, its particles ps) was written with this case's dx and
 * physics (a checkpoint without the attribute, from before it was written, is checked on dx
 * only); else -1 after log_error naming the first that changed. */
static int out_restart_same_physics(const solver *s, hid_t f, const char *path, const part_set *ps) {
    double was[OUT_PHYS_N], now[OUT_PHYS_N];
    out_physics(s, now);
    const char *what = NULL;
    double a = 0, b = 0;
    if (fabs(ps->dx - s->par.dx) > 1e-9 * s->par.dx) {
        what = "dx (m)";
        a = ps->dx;
        b = s->par.dx;
    } else if (H5Aexists_by_name(f, "solver/scalars", "physics", H5P_DEFAULT) > 0) {
        if (h5f_attr_get_f64(f, "solver/scalars", "physics", was, OUT_PHYS_N)) return -1;
        for (int k = 0; k < OUT_PHYS_N && !what; k++)
            if (fabs(was[k] - now[k]) > 1e-12 * fabs(now[k])) {
                what = out_phys_name[k];
                a = was[k];
                b = now[k];
            }
    }
    if (!what) return 0;
    log_error("%s: written with %s = %.9g, but the case now gives %.9g: a restart continues the "
              "same run; run without --restart to start afresh with the new value",
              path, what, a, b);
    return -1;
}

int out_restart(solver *s) {
    char path[1100];
    snprintf(path, sizeof path, "%s/checkpoint.h5", s->run_dir);
    hid_t f = h5f_open(path, "checkpoint", SOL_CHECKPOINT_VERSION);
    if (f < 0) return -1;
    part_set ps;
    double *d = NULL, *st = NULL, *sn = NULL, t;
    size_t nd = 0, nst = 0, nsn = 0;
    int64_t step, iv[4];
    int rc = part_read_group(f, path, &ps);
    if (rc) {
        h5f_close(f);
        return -1;
    }
    rc = h5f_attr_get_f64(f, ".", "time", &t, 1) || h5f_attr_get_i64(f, ".", "step", &step, 1) ||
         h5f_read_f64(f, "solver/scalars", &d, &nd) ||
         h5f_read_f64(f, "solver/snap_times", &st, &nst) ||
         h5f_read_f64(f, "solver/snap_n", &sn, &nsn) ||
         h5f_attr_get_i64(f, "solver/scalars", "flags", iv, 4);
    int64_t nid = -1;
    char *inputs = NULL;
    int32_t *cells = NULL;
    size_t ncells = 0;
    if (!rc)
        rc = h5f_attr_get_i64(f, "solver/scalars", "initial_particles", &nid, 1) ||
             h5f_attr_get_str(f, ".", "inputs", &inputs);
    if (!rc && h5f_exists(f, "solver/cells")) rc = h5f_read_i32(f, "solver/cells", &cells, &ncells);
    /* the checkpoint must continue a run of this particle file (outflow may have removed
     * particles since, so its count is at most the initial one) */
    char mine[512] = "";
    h5f_input_line(mine, sizeof mine, "particles", s->part_path);
    if (!rc && (nd != 6 || nsn != nst || nid != (int64_t)s->n_ids || ps.n > s->n_ids ||
                ps.dim != s->par.dim || !strstr(inputs, mine))) {
        log_error("%s: checkpoint does not match the case: it continues a run of %lld particles "
                  "(dim %d)%s; %s has %zu (dim %d)%s",
                  path, (long long)nid, ps.dim,
                  inputs && strstr(inputs, mine) ? "" : " from another particle file",
                  s->part_path, s->n_ids, s->par.dim,
                  s->inout ? ", with the room its inlets need by t_end (a restart needs the same "
                             "t_end and inlets)" : "");
        rc = -1;
    }
    free(inputs);
    if (!rc) rc = out_restart_same_physics(s, f, path, &ps);
    if (!rc) rc = wall_of(s)->restart(s, f, path); /* the boundary method's own state */
    h5f_close(f);
    if (rc) {
        part_free(&ps);
        free(d);
        free(st);
        free(sn);
        free(cells);
        return -1;
    }
    part_free(&s->ps);
    s->ps = ps;
    /* the set read back has room for its own count; every per-particle array has n_ids slots
     * (the inlets' room, inout_setup), and the sort's arrays follow ps.cap */
    if (part_reserve(&s->ps, s->n_ids)) {
        free(d);
        free(st);
        free(sn);
        free(cells);
        return -1;
    }
    /* without the last sort's cells (or with ones that do not fit the grid) the first sort is
     * the global one: a valid run, but not the uninterrupted one bit for bit */
    if (cells && cells_resume(s, cells, ncells))
        log_warn("%s: /solver/cells do not fit the grid; the restart sorts afresh", path);
    free(cells);
    s->t = t;
    s->step = step;
    s->dt = d[0];
    s->dt_prev = d[1];
    s->next_out = d[2];
    s->next_ckpt = d[3];
    s->stats.pstep_total = d[4];
    s->first_step = (int)iv[0];
    s->snap_count = (int)iv[1];
    s->stats.reflections = iv[2];
    s->stats.outflow_count = iv[3];
    s->stats.outflow_volume = d[5];
    free(s->snap_times);
    s->snap_times = st;
    free(s->snap_n);
    s->snap_n = sn;
    free(d);
    log_info("restarting from %s at t = %.6g s, step %ld", path, s->t, s->step);
    return 0;
}

/* A fresh run owns its run directory's products: snapshots, index and checkpoint of an earlier
 * run are removed first, so that no stale snapshot outlives the new run's. */
int out_clean_run(solver *s) {
    DIR *d = opendir(s->run_dir);
    if (!d) return 0;
    struct dirent *e;
    char path[1400];
    int rc = 0;
    while ((e = readdir(d))) {
        const char *n = e->d_name;
        size_t l = strlen(n);
        int snap = strncmp(n, "snap_", 5) == 0 && l > 3 && strcmp(n + l - 3, ".h5") == 0;
        if (!snap && strcmp(n, "particles.xdmf") && strcmp(n, "boundary.xdmf") &&
            strcmp(n, "checkpoint.h5") &&
            strcmp(n, "summary.txt") && strcmp(n, "grids.h5") && strcmp(n, "monitors.h5") &&
            strcmp(n, "sections.csv") && strcmp(n, "monitors.csv") && strcmp(n, "flow.csv"))
            continue;
        snprintf(path, sizeof path, "%s/%s", s->run_dir, n);
        if (remove(path)) {
            log_error("%s: cannot remove the earlier run's output: %s", path, strerror(errno));
            rc = -1;
        }
    }
    closedir(d);
    return rc;
}
