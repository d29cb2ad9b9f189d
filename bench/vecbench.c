/* vecbench: the time and the result of vec_rasterize() (common/vector.c) and dmg_cell_weights()
 * (stages/damage/cells.c) per feature, to compare two builds of them (docs/speed.md).
 *
 * Usage:
 *   vecbench [--dump FILE] TERRAIN.h5 VECTOR[:WIDTH]...  every feature of each vector file on the
 *       terrain's grid (a line with the width WIDTH m, default two cells)
 *   vecbench [--dump FILE] --synthetic  a 2000 x 2000 grid of 1 m: a wavy disc of 20,000 vertices
 *       with a hole of 2,000, and a meander line of 5,000 vertices 6 m wide
 *   vecbench [--dump FILE] --random N  N random polygons and N random lines on a 40 x 30 grid of
 *       1 m, their vertices and widths on a 0.5 m lattice, so that cell centres fall on edges
 *
 * Prints one line per feature: its kind, the cells vec_rasterize marks and the microseconds a
 * call takes (mean over calls repeated for 0.2 s), then for polygons the cells and the area
 * dmg_cell_weights gives and its time. --dump writes every marked cell, every weight (%.17g) and
 * the area bound area_tol to FILE, so that the dumps of two builds can be diffed; for the random
 * set also the cells whose centre lies on the edge of a footprint (within 1e-9 m), where two
 * rules may differ. Exit status 1 on an error. */
#include <math.h>
#include <ogr_api.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "../stages/damage/damage.h"
#include "log.h"
#include "terrain.h"
#include "vector.h"

/* Calls of a timed function are repeated for this long (s), at least vb_min_calls times; the
 * random set is not timed (one call each). */
static double vb_min_time = 0.2;
static long vb_min_calls = 3;

static double vb_now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* Microseconds per vec_rasterize() of feature i (mask cleared before each call); *n the cells. */
static double vb_time_raster(const vec_layer *L, size_t i, double width, const ter_grid *g,
                             uint8_t *mask, long *n) {
    double t0 = vb_now(), t;
    long calls = 0;
    do {
        memset(mask, 0, g->nx * g->ny);
        *n = vec_rasterize(L, i, width, g, mask, 1);
        calls++;
        t = vb_now() - t0;
    } while (*n >= 0 && (t < vb_min_time || calls < vb_min_calls));
    return 1e6 * t / (double)calls;
}

/* Microseconds per dmg_cell_weights() of polygon feature i; c keeps the last call's cells. */
static double vb_time_weights(const vec_layer *L, size_t i, const ter_grid *g, dmg_cells *c) {
    double t0 = vb_now(), t;
    long calls = 0;
    int rc;
    do {
        if (calls) dmg_cells_free(c);
        rc = dmg_cell_weights(L, i, g->nx, g->ny, g->gt, c);
        calls++;
        t = vb_now() - t0;
    } while (rc == 0 && (t < vb_min_time || calls < vb_min_calls));
    return rc < 0 ? -1 : 1e6 * t / (double)calls;
}

/* Times and dumps feature i of L (tag names it in the output). 0 or -1. */
static int vb_feature(const char *tag, const vec_layer *L, size_t i, double width,
                      const ter_grid *g, FILE *dump) {
    static const char *kinds[] = {"?", "point", "line", "polygon"};
    uint8_t *mask = malloc(g->nx * g->ny);
    if (!mask) return -1;
    long n;
    double us = vb_time_raster(L, i, width, g, mask, &n);
    printf("%-28s %-7s raster %7ld cells %10.1f us", tag, kinds[L->f[i].type], n, us);
    if (dump) {
        fprintf(dump, "R %s %ld:", tag, n);
        for (size_t k = 0; k < g->nx * g->ny; k++)
            if (mask[k]) fprintf(dump, " %zu", k);
        fputc('\n', dump);
    }
    free(mask);
    if (n < 0) return -1;
    if (L->f[i].type == VEC_POLYGON) {
        dmg_cells c;
        double wus = vb_time_weights(L, i, g, &c);
        if (wus < 0) return -1;
        printf("   weights %7zu cells %14.6f m2 %10.1f us", c.n, c.grid_area, wus);
        if (dump) {
            fprintf(dump, "W %s %zu %.17g %.17g:", tag, c.n, c.grid_area, c.area_tol);
            for (size_t k = 0; k < c.n; k++) fprintf(dump, " %zu=%.17g", c.cell[k], c.w[k]);
            fputc('\n', dump);
        }
        dmg_cells_free(&c);
    }
    putchar('\n');
    return 0;
}

/* Every feature of the vector files named in args (PATH or PATH:WIDTH) on the terrain's grid. */
static int vb_study(const char *terrain, char **args, int nargs, FILE *dump) {
    ter_grid g;
    if (ter_read_file(terrain, &g) < 0) return -1;
    int rc = 0;
    for (int a = 0; rc == 0 && a < nargs; a++) {
        char path[1024];
        snprintf(path, sizeof path, "%s", args[a]);
        char *colon = strrchr(path, ':');
        double width = 2 * g.gt[1];
        if (colon) {
            width = atof(colon + 1);
            *colon = 0;
        }
        vec_layer L;
        if (vec_read(path, g.crs_wkt, &L) < 0) {
            rc = -1;
            break;
        }
        const char *base = path + strlen(path); /* the file and its folder name it */
        for (int slashes = 0; base > path && slashes < 2; base--)
            if (base[-1] == '/' && ++slashes == 2) break;
        for (size_t i = 0; rc == 0 && i < L.n; i++) {
            char tag[128];
            snprintf(tag, sizeof tag, "%.100s#%zu", base, i);
            rc = vb_feature(tag, &L, i, width, &g, dump);
        }
        vec_free(&L);
    }
    ter_free(&g);
    return rc;
}

/* A closed ring of n vertices around (cx, cy): radius r x (1 + wave sin(k phi)). */
static OGRGeometryH vb_ring(double cx, double cy, double r, double wave, int k, int n) {
    OGRGeometryH ring = OGR_G_CreateGeometry(wkbLinearRing);
    for (int j = 0; j <= n; j++) {
        double phi = 2 * M_PI * (j % n) / n, rr = r * (1 + wave * sin(k * phi));
        OGR_G_AddPoint_2D(ring, cx + rr * cos(phi), cy + rr * sin(phi));
    }
    return ring;
}

/* A one-feature layer holding geometry geo (taken over) of kind type. */
static void vb_layer(vec_layer *L, OGRFeatureDefnH defn, OGRGeometryH geo, int type) {
    memset(L, 0, sizeof *L);
    snprintf(L->path, sizeof L->path, "synthetic");
    L->n = 1;
    L->f = calloc(1, sizeof *L->f);
    L->f[0].feat = OGR_F_Create(defn);
    L->f[0].type = type;
    OGR_F_SetGeometryDirectly((OGRFeatureH)L->f[0].feat, geo);
}

/* Dumps the cells whose centre lies within 1e-9 m of the edge of geometry geo's footprint (of a
 * polygon its rings, of a line the distance width / 2), where the two rules of a tie may differ. */
static void vb_ties(const char *tag, OGRGeometryH geo, int type, double width, const ter_grid *g,
                    FILE *dump) {
    OGRGeometryH edge = type == VEC_POLYGON ? OGR_G_Boundary(geo) : OGR_G_Clone(geo);
    double off = type == VEC_POLYGON ? 0 : width / 2;
    fprintf(dump, "T %s:", tag);
    for (size_t r = 0; r < g->ny; r++)
        for (size_t c = 0; c < g->nx; c++) {
            double X, Y;
            ter_cell_centre(g, r, c, &X, &Y);
            OGRGeometryH p = OGR_G_CreateGeometry(wkbPoint);
            OGR_G_SetPoint_2D(p, 0, X, Y);
            if (fabs(OGR_G_Distance(edge, p) - off) < 1e-9) fprintf(dump, " %zu", r * g->nx + c);
            OGR_G_DestroyGeometry(p);
        }
    fputc('\n', dump);
    OGR_G_DestroyGeometry(edge);
}

static int vb_run_one(const char *tag, OGRFeatureDefnH defn, OGRGeometryH geo, int type,
                      double width, const ter_grid *g, FILE *dump) {
    vec_layer L;
    vb_layer(&L, defn, geo, type);
    int rc = vb_feature(tag, &L, 0, width, g, dump);
    if (dump && vb_min_calls == 1) vb_ties(tag, geo, type, width, g, dump);
    vec_free(&L);
    return rc;
}

static int vb_synthetic(FILE *dump) {
    ter_grid g;
    const double gt[6] = {500000, 1, 0, 5002000, 0, -1};
    if (ter_alloc(&g, 2000, 2000, gt) < 0) return -1;
    OGRFeatureDefnH defn = OGR_FD_Create("synthetic");
    OGR_FD_Reference(defn); /* kept when the last feature is destroyed */
    OGRGeometryH disc = OGR_G_CreateGeometry(wkbPolygon);
    OGR_G_AddGeometryDirectly(disc, vb_ring(501000.3, 5001000.7, 800, 0.1, 37, 20000));
    OGR_G_AddGeometryDirectly(disc, vb_ring(501000.3, 5001000.7, 300, 0.05, 11, 2000));
    int rc = vb_run_one("disc 20000+2000 vertices", defn, disc, VEC_POLYGON, 0, &g, dump);
    OGRGeometryH line = OGR_G_CreateGeometry(wkbLineString);
    for (int j = 0; j < 5000; j++)
        OGR_G_AddPoint_2D(line, 500100.25 + 0.36 * j, 5001000 + 300 * sin(j * 0.01));
    if (rc == 0) rc = vb_run_one("meander 5000 vertices", defn, line, VEC_LINE, 6, &g, dump);
    else OGR_G_DestroyGeometry(line);
    OGR_FD_Release(defn);
    ter_free(&g);
    return rc;
}

/* A random point of the 0.5 m lattice in [x0, x0 + w] x [y0, y0 + h]. */
static void vb_lattice_point(unsigned *seed, double x0, double y0, double w, double h,
                             double *x, double *y) {
    *x = x0 + 0.5 * (rand_r(seed) % (int)(2 * w + 1));
    *y = y0 + 0.5 * (rand_r(seed) % (int)(2 * h + 1));
}

/* n random polygons (star-shaped rings of 3-12 lattice vertices; a quarter with a second ring,
 * which may cross the first, a quarter MultiPolygons of two parts, which may overlap) and n random lines (2-6 vertices, widths of 0.5-4 m) on a 40 x 30 grid of 1 m. */
static int vb_random(int n, FILE *dump) {
    ter_grid g;
    const double gt[6] = {500000, 1, 0, 5000030, 0, -1};
    if (ter_alloc(&g, 40, 30, gt) < 0) return -1;
    vb_min_time = 0;
    vb_min_calls = 1;
    OGRFeatureDefnH defn = OGR_FD_Create("random");
    OGR_FD_Reference(defn); /* kept when the last feature is destroyed */
    unsigned seed = 12345;
    int rc = 0;
    for (int k = 0; rc == 0 && k < n; k++) {
        int form = rand_r(&seed) % 4; /* 0: a ring and a second ring (even-odd), 1: two parts */
        OGRGeometryH poly = OGR_G_CreateGeometry(form == 1 ? wkbMultiPolygon : wkbPolygon);
        for (int p = 0; p < (form < 2 ? 2 : 1); p++) {
            double cx, cy;
            vb_lattice_point(&seed, 499995, 4999995, 50, 40, &cx, &cy);
            int nv = 3 + rand_r(&seed) % 10;
            double r = 1 + rand_r(&seed) % 15;
            OGRGeometryH ring = OGR_G_CreateGeometry(wkbLinearRing);
            for (int j = 0; j <= nv; j++) {
                double phi = 2 * M_PI * (j % nv) / nv, rr = r * (j % nv % 2 ? 1 : 0.6);
                OGR_G_AddPoint_2D(ring, cx + round(2 * rr * cos(phi)) / 2,
                                  cy + round(2 * rr * sin(phi)) / 2);
            }
            if (form == 1) {
                OGRGeometryH part = OGR_G_CreateGeometry(wkbPolygon);
                OGR_G_AddGeometryDirectly(part, ring);
                OGR_G_AddGeometryDirectly(poly, part);
            } else {
                OGR_G_AddGeometryDirectly(poly, ring);
            }
        }
        char tag[64];
        snprintf(tag, sizeof tag, "random polygon %d", k);
        rc = vb_run_one(tag, defn, poly, VEC_POLYGON, 0, &g, dump);
        OGRGeometryH line = OGR_G_CreateGeometry(wkbLineString);
        int nv = 2 + rand_r(&seed) % 5;
        for (int j = 0; j < nv; j++) {
            double x, y;
            vb_lattice_point(&seed, 499995, 4999995, 50, 40, &x, &y);
            OGR_G_AddPoint_2D(line, x, y);
        }
        double width = 0.5 * (1 + rand_r(&seed) % 8);
        snprintf(tag, sizeof tag, "random line %d", k);
        if (rc == 0) rc = vb_run_one(tag, defn, line, VEC_LINE, width, &g, dump);
        else OGR_G_DestroyGeometry(line);
    }
    OGR_FD_Release(defn);
    ter_free(&g);
    return rc;
}

int main(int argc, char **argv) {
    log_init("vecbench");
    FILE *dump = NULL;
    int a = 1;
    if (a + 1 < argc && strcmp(argv[a], "--dump") == 0) {
        dump = fopen(argv[a + 1], "w");
        if (!dump) {
            perror(argv[a + 1]);
            return 1;
        }
        a += 2;
    }
    int rc;
    if (a < argc && strcmp(argv[a], "--synthetic") == 0) rc = vb_synthetic(dump);
    else if (a + 1 < argc && strcmp(argv[a], "--random") == 0) rc = vb_random(atoi(argv[a + 1]), dump);
    else if (a + 1 < argc) rc = vb_study(argv[a], argv + a + 1, argc - a - 1, dump);
    else {
        fprintf(stderr, "usage: vecbench [--dump FILE] TERRAIN.h5 VECTOR[:WIDTH]... | --synthetic "
                        "| --random N\n");
        return 2;
    }
    if (dump) fclose(dump);
    return rc < 0 ? 1 : 0;
}
