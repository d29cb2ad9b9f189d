/* spate-particles on terrain: water bodies of a scene (spate-extrude) filled with particles
 * above the terrain faces of the boundary (spate-perimeter). See particles.h. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "log.h"
#include "particles.h"

/* Faces binned by plan position on a uniform grid, for "which faces lie over (X, Y)?" */
typedef struct {
    double lo[2], cell;
    size_t n[2];
    size_t *start;      /* n[0] n[1] + 1 */
    int32_t *idx;
} plan_bins;

static void face_plan_box(const boundary_set *b, size_t f, double lo[2], double hi[2]) {
    lo[0] = lo[1] = INFINITY;
    hi[0] = hi[1] = -INFINITY;
    for (int k = 0; k < 4 && b->face[4 * f + k] >= 0; k++)
        for (int a = 0; a < 2; a++) {
            double v = b->vert[3 * (size_t)b->face[4 * f + k] + a];
            lo[a] = fmin(lo[a], v);
            hi[a] = fmax(hi[a], v);
        }
}

static size_t bin_index(const plan_bins *pb, int a, double v) {
    double q = floor((v - pb->lo[a]) / pb->cell);
    if (q < 0) q = 0;
    if (q > (double)(pb->n[a] - 1)) q = (double)(pb->n[a] - 1);
    return (size_t)q;
}

/* Two passes (count, fill) of every face into the bins its plan box, grown by `margin`,
 * overlaps. */
static int plan_bins_build(plan_bins *pb, const boundary_set *b, double cell, double margin) {
    memset(pb, 0, sizeof *pb);
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (size_t v = 0; v < b->nv; v++)
        for (int a = 0; a < 2; a++) {
            lo[a] = fmin(lo[a], b->vert[3 * v + a]);
            hi[a] = fmax(hi[a], b->vert[3 * v + a]);
        }
    pb->cell = cell;
    for (int a = 0; a < 2; a++) {
        pb->lo[a] = lo[a];
        pb->n[a] = (size_t)fmax(1, ceil((hi[a] - lo[a]) / cell));
    }
    size_t nb = pb->n[0] * pb->n[1];
    pb->start = calloc(nb + 1, sizeof(size_t));
    if (!pb->start) return -1;
    for (int pass = 0; pass < 2; pass++) {
        size_t *fill = NULL;
        if (pass == 1) {
            for (size_t k = 0; k < nb; k++) pb->start[k + 1] += pb->start[k];
            pb->idx = malloc((pb->start[nb] + 1) * sizeof(int32_t));
            fill = calloc(nb, sizeof(size_t));
            if (!pb->idx || !fill) {
                free(fill);
                return -1;
            }
        }
        for (size_t f = 0; f < b->nf; f++) {
            double flo[2], fhi[2];
            face_plan_box(b, f, flo, fhi);
            for (int a = 0; a < 2; a++) {
                flo[a] -= margin;
                fhi[a] += margin;
            }
            size_t i0 = bin_index(pb, 0, flo[0]), i1 = bin_index(pb, 0, fhi[0]);
            size_t j0 = bin_index(pb, 1, flo[1]), j1 = bin_index(pb, 1, fhi[1]);
            for (size_t j = j0; j <= j1; j++)
                for (size_t i = i0; i <= i1; i++) {
                    size_t k = j * pb->n[0] + i;
                    if (pass == 0) pb->start[k + 1]++;
                    else pb->idx[pb->start[k] + fill[k]++] = (int32_t)f;
                }
        }
        free(fill);
    }
    return 0;
}

static void plan_bins_free(plan_bins *pb) {
    free(pb->start);
    free(pb->idx);
}

/* Height at (X, Y) of the plane of triangle (a, b, c) when (X, Y) lies inside its plan
 * projection (edges included); returns 0 and leaves *z when it does not or the triangle is
 * vertical. */
static int tri_height(const double *a, const double *b, const double *c, double X, double Y,
                      double *z) {
    double d = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]);
    if (fabs(d) < 1e-12) return 0;
    double l1 = ((X - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (Y - a[1])) / d;
    double l2 = ((b[0] - a[0]) * (Y - a[1]) - (X - a[0]) * (b[1] - a[1])) / d;
    const double e = -1e-9;
    if (l1 < e || l2 < e || l1 + l2 > 1 - e) return 0;
    *z = a[2] + l1 * (b[2] - a[2]) + l2 * (c[2] - a[2]);
    return 1;
}

/* Distance from p to triangle (a, b, c): the closest point by the Voronoi regions of the
 * vertices, edges and face (Ericson, Real-Time Collision Detection, 5.1.5). */
static double tri_distance(const double *p, const double *a, const double *b, const double *c) {
    double ab[3], ac[3], ap[3], q[3];
    for (int i = 0; i < 3; i++) {
        ab[i] = b[i] - a[i];
        ac[i] = c[i] - a[i];
        ap[i] = p[i] - a[i];
    }
#define DOT(u, v) ((u)[0] * (v)[0] + (u)[1] * (v)[1] + (u)[2] * (v)[2])
    double d1 = DOT(ab, ap), d2 = DOT(ac, ap);
    double bp[3] = {p[0] - b[0], p[1] - b[1], p[2] - b[2]}, cp[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
    double d3 = DOT(ab, bp), d4 = DOT(ac, bp), d5 = DOT(ab, cp), d6 = DOT(ac, cp);
    double va = d3 * d6 - d5 * d4, vb = d5 * d2 - d1 * d6, vc = d1 * d4 - d3 * d2;
#undef DOT
    double u = 0, v = 0; /* q = a + u ab + v ac */
    if (d1 <= 0 && d2 <= 0) {
    } else if (d3 >= 0 && d4 <= d3) {
        u = 1;
    } else if (vc <= 0 && d1 >= 0 && d3 <= 0) {
        u = d1 / (d1 - d3);
    } else if (d6 >= 0 && d5 <= d6) {
        v = 1;
    } else if (vb <= 0 && d2 >= 0 && d6 <= 0) {
        v = d2 / (d2 - d6);
    } else if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
        double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        u = 1 - w;
        v = w;
    } else {
        double den = 1 / (va + vb + vc);
        u = vb * den;
        v = vc * den;
    }
    for (int i = 0; i < 3; i++) q[i] = a[i] + u * ab[i] + v * ac[i] - p[i];
    return sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
}

/* Is p closer than dx/2 to a wall or structure face, or than dx/4 to a terrain face (a bottom
 * particle stands dx/2 above the terrain under it, less on a slope)? */
static int too_close(const plan_bins *pb, const boundary_set *b, const double *p, double dx) {
    if (p[0] < pb->lo[0] || p[1] < pb->lo[1]) return 0;
    size_t k = bin_index(pb, 1, p[1]) * pb->n[0] + bin_index(pb, 0, p[0]);
    for (size_t q = pb->start[k]; q < pb->start[k + 1]; q++) {
        size_t f = (size_t)pb->idx[q];
        const int32_t *v = &b->face[4 * f];
        double lim = b->group[f] == 0 ? 0.25 * dx : 0.5 * dx;
        int nt = v[3] >= 0 ? 2 : 1;
        for (int t = 0; t < nt; t++)
            if (tri_distance(p, &b->vert[3 * (size_t)v[0]], &b->vert[3 * (size_t)v[t + 1]],
                             &b->vert[3 * (size_t)v[t + 2]]) < lim)
                return 1;
    }
    return 0;
}

/* The faces over (X, Y): the highest terrain face (group 0) under the column goes to *zt (-inf
 * when none), and the number of structure faces (group >= 2) above height Z to *above. */
static void column_query(const plan_bins *pb, const boundary_set *b, double X, double Y, double Z,
                         double *zt, int *above) {
    *zt = -INFINITY;
    *above = 0;
    if (X < pb->lo[0] || Y < pb->lo[1]) return;
    size_t k = bin_index(pb, 1, Y) * pb->n[0] + bin_index(pb, 0, X);
    for (size_t q = pb->start[k]; q < pb->start[k + 1]; q++) {
        size_t f = (size_t)pb->idx[q];
        if (b->group[f] == 1) continue; /* vertical NODATA walls */
        const int32_t *v = &b->face[4 * f];
        int nt = v[3] >= 0 ? 2 : 1;
        for (int t = 0; t < nt; t++) {
            double z;
            if (!tri_height(&b->vert[3 * (size_t)v[0]], &b->vert[3 * (size_t)v[t + 1]],
                            &b->vert[3 * (size_t)v[t + 2]], X, Y, &z))
                continue;
            if (b->group[f] == 0) *zt = fmax(*zt, z);
            else if (z > Z) (*above)++;
            break;
        }
    }
}

/* Lattice: x = (i + 0.5) dx, y = (j + 0.5) dx in local coordinates over the wet cells' extent;
 * in each wet column, round((level - zt) / dx) layers z = zt + (k + 0.5) dx above the terrain
 * face under it (zt), outside every structure (an even number of structure faces above the
 * point), and clear of the faces (too_close). Two passes: count, then fill. */
static size_t fill_pass(const case_t *c, const scene_t *sc, const boundary_set *b, const plan_bins *pb,
                        double c0, part_set *ps, double *vol_by_body) {
    const ter_grid *t = &sc->t;
    double dx = c->dx, gv = fabs(c->gravity[2]);
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (size_t r = 0; r < t->ny; r++)
        for (size_t q = 0; q < t->nx; q++) {
            if (sc->body[r * t->nx + q] < 0) continue;
            double X, Y;
            ter_cell_centre(t, r, q, &X, &Y);
            lo[0] = fmin(lo[0], X - t->gt[1]);
            hi[0] = fmax(hi[0], X + t->gt[1]);
            lo[1] = fmin(lo[1], Y + t->gt[5]);
            hi[1] = fmax(hi[1], Y - t->gt[5]);
        }
    long i0 = (long)floor((lo[0] - t->origin[0]) / dx), i1 = (long)ceil((hi[0] - t->origin[0]) / dx);
    long j0 = (long)floor((lo[1] - t->origin[1]) / dx), j1 = (long)ceil((hi[1] - t->origin[1]) / dx);
    size_t m = 0;
    for (long j = j0; j <= j1; j++)
        for (long i = i0; i <= i1; i++) {
            double x = (i + 0.5) * dx, y = (j + 0.5) * dx;
            size_t r, q;
            if (ter_cell_of(t, x + t->origin[0], y + t->origin[1], &r, &q)) continue;
            int32_t body = sc->body[r * t->nx + q];
            if (body < 0) continue;
            double level = sc->level[r * t->nx + q] - t->origin[2], zt;
            int above;
            column_query(pb, b, x, y, level, &zt, &above);
            if (!isfinite(zt)) continue;
            /* the water column [zt, level] holds round(depth / dx) layers, stacked from the
             * terrain: the column's volume is right to dx/2 either way, not short by dx/2 on
             * average as when stacking down from the level; hydrostatics from the top layer's
             * top, the free surface of the discrete column */
            long layers = lround((level - zt) / dx);
            double top = zt + layers * dx;
            for (long k = 0; k < layers; k++) {
                double z = zt + (k + 0.5) * dx, zk;
                column_query(pb, b, x, y, z, &zk, &above);
                double pt[3] = {x, y, z};
                if (above % 2 || too_close(pb, b, pt, dx)) continue;
                if (vol_by_body) vol_by_body[body] += dx * dx * dx;
                if (ps) {
                    double p, rho;
                    particles_hydrostatic(c, c0, top - z, gv, &p, &rho);
                    ps->x[0][m] = x;
                    ps->x[1][m] = y;
                    ps->x[2][m] = z;
                    ps->p[m] = p;
                    ps->rho[m] = rho;
                    ps->mass[m] = rho * dx * dx * dx;
                    ps->id[m] = (int32_t)m;
                    ps->kind[m] = PART_FLUID;
                }
                m++;
            }
        }
    return m;
}

/* deepest water column of the scene: max over wet cells of level - z */
static double scene_water_column(const scene_t *sc) {
    double h = 0;
    size_t n = sc->t.nx * sc->t.ny;
    for (size_t k = 0; k < n; k++)
        if (sc->body[k] >= 0 && sc->level[k] - sc->t.z[k] > h) h = sc->level[k] - sc->t.z[k];
    return h;
}

/* Refuses, before any filling, a water body whose level stands above every face of the
 * boundary (terrain, walls, structures: nothing holds that water), and water that would make
 * more particles than the ids can number or than the solver could hold in this machine's
 * memory (the count estimated from the scene's cells). 0, or -1 after log_error. */
static int terrain_check_size(const case_t *c, const scene_t *sc, const boundary_set *b) {
    const ter_grid *t = &sc->t;
    double top = -INFINITY;
    for (size_t v = 0; v < b->nv; v++) top = fmax(top, b->vert[3 * v + 2]);
    top += t->origin[2];
    for (size_t k = 0; k < sc->nbodies; k++)
        if (sc->bodies[k].level > top + c->dx) {
            log_error("%s: water body %s: level %g m stands above the highest point of the "
                      "boundary (%g m: terrain, walls and structures): nothing holds that water",
                      c->path, sc->bodies[k].name, sc->bodies[k].level, top);
            return -1;
        }
    double cell = fabs(t->gt[1] * t->gt[5]), vol = 0;
    for (size_t i = 0; i < t->nx * t->ny; i++)
        if (sc->body[i] >= 0 && sc->level[i] > t->z[i]) vol += (sc->level[i] - t->z[i]) * cell;
    char what[64];
    snprintf(what, sizeof what, "the water bodies (%.4g m3)", vol);
    return particles_fit(c, what, vol / (c->dx * c->dx * c->dx));
}

int particles_build_terrain(case_t *c, const scene_t *sc, const boundary_set *b, part_set *ps) {
    memset(ps, 0, sizeof *ps);
    if (sc->nbodies == 0) {
        log_error("%s: the scene has no water body: nothing to fill with particles", c->path);
        return -1;
    }
    if (terrain_check_size(c, sc, b)) return -1;
    c->water_column = scene_water_column(sc);
    double c0 = case_sound_speed(c);
    if (c0 < 0) return -1;
    plan_bins pb;
    if (plan_bins_build(&pb, b, fmax(sc->t.gt[1], c->dx), 0.5 * c->dx) < 0) {
        plan_bins_free(&pb);
        log_error("%s: out of memory binning %zu faces", c->path, b->nf);
        return -1;
    }
    double *vol = calloc(sc->nbodies, sizeof(double));
    size_t n = vol ? fill_pass(c, sc, b, &pb, c0, NULL, vol) : 0;
    int rc = -1;
    if (!vol) log_error("%s: out of memory", c->path);
    else if (n == 0)
        log_error("%s: no particle fits between the terrain and the water levels at dx = %g m "
                  "(the bodies are shallower than dx?)", c->path, c->dx);
    else if (n > (size_t)INT32_MAX) log_error("%s: more than %d particles", c->path, INT32_MAX);
    else if (part_alloc(ps, 3, n) < 0) log_error("%s: out of memory for %zu particles", c->path, n);
    else {
        ps->dx = c->dx;
        ps->h = c->h_over_dx * c->dx;
        ps->n = fill_pass(c, sc, b, &pb, c0, ps, NULL);
        for (size_t k = 0; k < sc->nbodies; k++)
            log_info("%s: %.6g m3 in particles (scene: %.6g m3, %+.2f %%)", sc->bodies[k].name,
                     vol[k], sc->bodies[k].volume,
                     sc->bodies[k].volume > 0 ? 100 * (vol[k] / sc->bodies[k].volume - 1) : 0.0);
        rc = 0;
    }
    free(vol);
    plan_bins_free(&pb);
    return rc;
}

int particles_write_terrain(const case_t *c, const scene_t *sc, const part_set *ps,
                            const char *ppath, const char *scene_path, const char *bnd_path) {
    char inputs[4096];
    inputs[0] = 0;
    if (h5f_input_line(inputs, sizeof inputs, "case", c->path) < 0 ||
        h5f_input_line(inputs, sizeof inputs, "scene", scene_path) < 0 ||
        h5f_input_line(inputs, sizeof inputs, "boundary", bnd_path) < 0)
        return -1;
    h5f_meta meta = {sc->t.crs_wkt, {sc->t.origin[0], sc->t.origin[1], sc->t.origin[2]}, inputs};
    h5f_writer w;
    if (h5f_create(&w, ppath, "particles", PART_SCHEMA_VERSION, &meta) < 0) return -1;
    double col = c->water_column;
    if (part_write_group(w.file, ps) < 0 ||
        h5f_attr_set_f64(w.file, "particles", "water_column", &col, 1) < 0) {
        h5f_abort(&w);
        return -1;
    }
    return h5f_commit(&w);
}
