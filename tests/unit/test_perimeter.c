/* Unit tests for spate-perimeter (the sources of stages/perimeter/, compiled in here): terrain triangles on
 * grids filled in code, orientation, NODATA walls, simplification (flat, tilted, bumpy, mixed;
 * watertight, area kept), and structures from ASCII PLY files (repair, orientation, placement
 * precision, errors), the whole build and the file. */
#include "../../stages/perimeter/mesh.c"
#include "../../stages/perimeter/perimeter.c"
#include "../../stages/perimeter/surface.c"

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "test_util.h"

static int group_setup(void **state) {
    (void)state;
    return tmpdir_make("perim");
}

/* nx x ny grid of 2 m cells, lower-left corner at (x0, y0), origin at that corner. */
static void grid(ter_grid *t, size_t nx, size_t ny, double x0, double y0) {
    double gt[6] = {x0, 2.0, 0, y0 + 2.0 * (double)ny, 0, -2.0};
    assert_int_equal(ter_alloc(t, nx, ny, gt), 0);
    t->origin[0] = x0;
    t->origin[1] = y0;
    t->origin[2] = 0;
    for (size_t k = 0; k < nx * ny; k++) t->z[k] = 10.0;
}

/* Newell normal of face f. */
static void face_normal(const boundary_set *b, size_t f, double n[3]) {
    const int32_t *row = b->face + 4 * f;
    int m = row[3] < 0 ? 3 : 4;
    n[0] = n[1] = n[2] = 0;
    for (int i = 0; i < m; i++) {
        const double *p = b->vert + 3 * row[i], *q = b->vert + 3 * row[(i + 1) % m];
        n[0] += (p[1] - q[1]) * (p[2] + q[2]);
        n[1] += (p[2] - q[2]) * (p[0] + q[0]);
        n[2] += (p[0] - q[0]) * (p[1] + q[1]);
    }
}

static size_t count_group(const boundary_set *b, int g) {
    size_t n = 0;
    for (size_t f = 0; f < b->nf; f++) n += b->group[f] == g;
    return n;
}

/* Sum of the plan areas of the faces of group g (half the Newell z component). */
static double plan_area(const boundary_set *b, int g) {
    double a = 0;
    for (size_t f = 0; f < b->nf; f++) {
        if (b->group[f] != g) continue;
        double n[3];
        face_normal(b, f, n);
        a += 0.5 * n[2];
    }
    return a;
}

/* Edges of group-g faces used once that do not lie on the grid outline (x or y at the extreme
 * centre lines): a T-junction or a hole shows up as such an edge. */
static size_t inner_open_edges(const boundary_set *b, int g, double xlo, double xhi, double ylo,
                               double yhi) {
    size_t n = 0;
    for (size_t f = 0; f < b->nf; f++) {
        if (b->group[f] != g) continue;
        const int32_t *row = b->face + 4 * f;
        int m = row[3] < 0 ? 3 : 4;
        for (int i = 0; i < m; i++) {
            int32_t u = row[i], v = row[(i + 1) % m], uses = 0;
            for (size_t h = 0; h < b->nf; h++) {
                if (b->group[h] != g) continue;
                const int32_t *r2 = b->face + 4 * h;
                int m2 = r2[3] < 0 ? 3 : 4;
                for (int j = 0; j < m2; j++) {
                    int32_t a = r2[j], c = r2[(j + 1) % m2];
                    uses += (a == u && c == v) || (a == v && c == u);
                }
            }
            if (uses != 1) {
                if (uses > 2) n++;
                if (uses != 1) continue;
            }
            const double *p = b->vert + 3 * u, *q = b->vert + 3 * v;
            int outline = (p[0] == q[0] && (fabs(p[0] - xlo) < 1e-9 || fabs(p[0] - xhi) < 1e-9)) ||
                          (p[1] == q[1] && (fabs(p[1] - ylo) < 1e-9 || fabs(p[1] - yhi) < 1e-9));
            n += !outline;
        }
    }
    return n;
}

static void assert_terrain_up(const boundary_set *b) {
    for (size_t f = 0; f < b->nf; f++) {
        if (b->group[f] != PERIM_GROUP_TERRAIN) continue;
        double n[3];
        face_normal(b, f, n);
        if (!(n[2] > 0)) fail_msg("terrain face %zu has normal z %g", f, n[2]);
    }
}

/* ---- terrain surface ---- */

static void test_grid_4x4(void **state) {
    (void)state;
    ter_grid t;
    grid(&t, 4, 4, 500000, 5000000);
    for (size_t k = 0; k < 16; k++) t.z[k] = 10.0 + 0.1 * (double)(k % 4) + 0.37 * (double)(k / 4);
    boundary_set b;
    boundary_init(&b, 3);
    perim_report rep = {0};
    assert_int_equal(perim_terrain(&t, NULL, NULL, 0, 1, 1, 20, &b, &rep), 0);
    assert_int_equal(b.nf, 18);
    assert_int_equal(rep.terrain_faces, 18);
    assert_int_equal(rep.terrain_faces_full, 18);
    assert_int_equal(rep.wall_faces, 0); /* the grid outline stays open */
    assert_int_equal(b.nv, 16);
    assert_terrain_up(&b);
    for (size_t f = 0; f < b.nf; f++) {
        assert_int_equal(b.face[4 * f + 3], -1);
        assert_int_equal(b.slip[f], 1);
    }
    /* local coordinates: centres at 1, 3, 5, 7 m from the lower-left corner */
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t v = 0; v < b.nv; v++)
        for (int d = 0; d < 3; d++) {
            lo[d] = fmin(lo[d], b.vert[3 * v + d]);
            hi[d] = fmax(hi[d], b.vert[3 * v + d]);
        }
    assert_near(lo[0], 1.0, 1e-9);
    assert_near(hi[0], 7.0, 1e-9);
    assert_near(lo[1], 1.0, 1e-9);
    assert_near(hi[1], 7.0, 1e-9);
    assert_near(plan_area(&b, 0), 9 * 4.0, 1e-9);
    assert_int_equal(inner_open_edges(&b, 0, 1, 7, 1, 7), 0);
    boundary_free(&b);
    ter_free(&t);
}

/* Triangles of the 2 x 2 grid (one quad) that contain both lattice corners i and j. */
static int tri_with(const boundary_set *b, const ter_grid *t, int i, int j) {
    double xi = 1 + 2.0 * (i % 2), yi = 3 - 2.0 * (i / 2), xj = 1 + 2.0 * (j % 2), yj = 3 - 2.0 * (j / 2);
    int n = 0;
    (void)t;
    for (size_t f = 0; f < b->nf; f++) {
        int hi = 0, hj = 0;
        for (int k = 0; k < 3; k++) {
            const double *p = b->vert + 3 * b->face[4 * f + k];
            hi |= p[0] == xi && p[1] == yi;
            hj |= p[0] == xj && p[1] == yj;
        }
        n += hi && hj;
    }
    return n;
}

/* The diagonal of each quad is the shorter in 3D: corners a (0), b (1), c (3), d (2). */
static void test_diagonal(void **state) {
    (void)state;
    ter_grid t;
    grid(&t, 2, 2, 0, 0);
    t.z[2] = 14; /* d high: a-c is the shorter diagonal */
    boundary_set b;
    boundary_init(&b, 3);
    perim_report rep = {0};
    assert_int_equal(perim_terrain(&t, NULL, NULL, 0, 0, 1, 20, &b, &rep), 0);
    assert_int_equal(b.nf, 2);
    assert_int_equal(tri_with(&b, &t, 0, 3), 2);
    boundary_free(&b);
    t.z[2] = 10;
    t.z[3] = 14; /* c high: b-d */
    boundary_init(&b, 3);
    assert_int_equal(perim_terrain(&t, NULL, NULL, 0, 0, 1, 20, &b, &rep), 0);
    assert_int_equal(tri_with(&b, &t, 1, 2), 2);
    assert_terrain_up(&b);
    boundary_free(&b);
    ter_free(&t);
}

/* One NaN cell inside: 4 partial quads of one triangle each, 4 walls round the hole. */
static void test_nan_walls(void **state) {
    (void)state;
    ter_grid t;
    grid(&t, 4, 4, 0, 0);
    t.z[1 * 4 + 1] = NAN;
    t.z[2 * 4 + 3] = 12.0;
    double level[16];
    for (int k = 0; k < 16; k++) level[k] = NAN;
    level[0] = 14.0; /* water above the highest terrain */
    boundary_set b;
    boundary_init(&b, 3);
    perim_report rep = {0};
    assert_int_equal(perim_terrain(&t, "t.h5", level, 0, 0, 1, 5, &b, &rep), 0);
    assert_int_equal(count_group(&b, 0), 14);
    assert_int_equal(count_group(&b, 1), 4);
    assert_int_equal(rep.wall_faces, 4);
    assert_near(rep.wall_top, 19.0, 1e-12);
    assert_terrain_up(&b);
    assert_near(plan_area(&b, 0), (5 + 0.5 * 4) * 4.0, 1e-9);
    /* the hole's centre, local: cell (1,1) at x = 3, y = 8 - 3 = 5 */
    for (size_t f = 0; f < b.nf; f++) {
        if (b.group[f] != 1) continue;
        double n[3], mid[3] = {0, 0, 0};
        face_normal(&b, f, n);
        assert_near(n[2], 0.0, 1e-9);
        for (int i = 0; i < 4; i++)
            for (int d = 0; d < 3; d++) mid[d] += 0.25 * b.vert[3 * b.face[4 * f + i] + d];
        /* facing the terrain: away from the hole */
        assert_true(n[0] * (mid[0] - 3) + n[1] * (mid[1] - 5) > 0);
        int tops = 0;
        for (int i = 0; i < 4; i++) tops += b.vert[3 * b.face[4 * f + i] + 2] == 19.0;
        assert_int_equal(tops, 2);
    }
    /* terrain + walls: the hole is closed, only the outline and the wall tops are open */
    assert_int_equal(inner_open_edges(&b, 0, 1, 7, 1, 7), 4);
    boundary_free(&b);
    /* nodata = outflow: no walls */
    boundary_init(&b, 3);
    assert_int_equal(perim_terrain(&t, "t.h5", level, 0, 0, 0, 5, &b, &rep), 0);
    assert_int_equal(count_group(&b, 1), 0);
    boundary_free(&b);
    ter_free(&t);
}

/* NaN at a corner: one wall; on the edge of the grid: two walls, the outline stays open. */
static void test_nan_edge_corner(void **state) {
    (void)state;
    ter_grid t;
    grid(&t, 4, 4, 0, 0);
    t.z[0] = NAN;
    boundary_set b;
    boundary_init(&b, 3);
    perim_report rep = {0};
    assert_int_equal(perim_terrain(&t, NULL, NULL, 0, 0, 1, 5, &b, &rep), 0);
    assert_int_equal(count_group(&b, 0), 17);
    assert_int_equal(rep.wall_faces, 1);
    boundary_free(&b);
    t.z[0] = 10;
    t.z[1] = NAN;
    boundary_init(&b, 3);
    assert_int_equal(perim_terrain(&t, NULL, NULL, 0, 0, 1, 5, &b, &rep), 0);
    assert_int_equal(count_group(&b, 0), 16);
    assert_int_equal(rep.wall_faces, 2);
    /* the two walls share their top vertex over centre (1,1) */
    assert_int_equal(b.nv, 15 + 3);
    boundary_free(&b);
    ter_free(&t);
}

static void test_no_valid_cell(void **state) {
    (void)state;
    ter_grid t;
    grid(&t, 3, 3, 0, 0);
    for (int k = 0; k < 9; k++) t.z[k] = NAN;
    boundary_set b;
    boundary_init(&b, 3);
    perim_report rep = {0};
    assert_int_equal(perim_terrain(&t, "t.h5", NULL, 0, 0, 1, 5, &b, &rep), -1);
    boundary_free(&b);
    /* valid cells but no three neighbours: no face */
    t.z[0] = 1;
    t.z[8] = 1;
    boundary_init(&b, 3);
    assert_int_equal(perim_terrain(&t, "t.h5", NULL, 0, 0, 1, 5, &b, &rep), -1);
    boundary_free(&b);
    ter_free(&t);
}

/* ---- simplification ---- */

/* Simplified surface: normals up, and open edges only on the outline and the `holes` edges that
 * face NaN cells. */
static size_t simplified(ter_grid *t, double tol, size_t holes, boundary_set *b, perim_report *rep) {
    boundary_init(b, 3);
    assert_int_equal(perim_terrain(t, NULL, NULL, tol, 0, 1, 5, b, rep), 0);
    assert_terrain_up(b);
    double xlo = 1, xhi = 2.0 * (double)t->nx - 1, ylo = 1, yhi = 2.0 * (double)t->ny - 1;
    assert_int_equal(inner_open_edges(b, 0, xlo, xhi, ylo, yhi), holes);
    return count_group(b, 0);
}

static void test_simplify_flat_tilted(void **state) {
    (void)state;
    ter_grid t;
    grid(&t, 12, 12, 300000, 4000000);
    boundary_set b;
    perim_report rep = {0};
    size_t n = simplified(&t, 0.01, 0, &b, &rep);
    assert_int_equal(rep.terrain_faces_full, 2 * 11 * 11);
    assert_true(n <= 4);
    assert_int_equal(n, rep.terrain_faces);
    assert_near(plan_area(&b, 0), 11 * 11 * 4.0, 1e-6);
    boundary_free(&b);
    for (size_t r = 0; r < 12; r++)
        for (size_t c = 0; c < 12; c++) t.z[r * 12 + c] = 100.0 + 0.3 * (double)c - 0.7 * (double)r;
    n = simplified(&t, 0.01, 0, &b, &rep);
    assert_true(n <= 4);
    assert_near(plan_area(&b, 0), 11 * 11 * 4.0, 1e-6);
    /* the plane is kept: every vertex on it */
    for (size_t v = 0; v < b.nv; v++) {
        double c = (b.vert[3 * v] - 1) / 2, r = 11 - (b.vert[3 * v + 1] - 1) / 2;
        assert_near(b.vert[3 * v + 2], 100.0 + 0.3 * c - 0.7 * r, 1e-9);
    }
    boundary_free(&b);
    ter_free(&t);
}

static void test_simplify_bumpy(void **state) {
    (void)state;
    ter_grid t;
    grid(&t, 12, 12, 0, 0);
    srand(7);
    for (size_t k = 0; k < 144; k++) t.z[k] = 10.0 + (double)rand() / RAND_MAX;
    boundary_set b;
    perim_report rep = {0};
    size_t n = simplified(&t, 0.01, 0, &b, &rep);
    assert_int_equal(n, 2 * 11 * 11);
    boundary_free(&b);
    ter_free(&t);
}

/* Flat with a bump and a NaN hole: merged where flat, watertight, area kept, vertices exact. */
static void test_simplify_mixed(void **state) {
    (void)state;
    ter_grid t;
    grid(&t, 20, 15, 0, 0);
    t.z[5 * 20 + 6] = 13.0;
    t.z[9 * 20 + 15] = NAN;
    t.z[12 * 20 + 3] = 10.5;
    boundary_set b;
    perim_report rep = {0};
    size_t n = simplified(&t, 0.01, 4, &b, &rep);
    size_t full = 2 * 19 * 14 - 4;
    assert_int_equal(rep.terrain_faces_full, full);
    assert_true(n < full / 3);
    assert_near(plan_area(&b, 0), (19 * 14 - 4 + 0.5 * 4) * 4.0, 1e-6);
    assert_int_equal(rep.wall_faces, 4);
    /* faces with the raised vertex exist: it was not merged away */
    int seen = 0;
    for (size_t v = 0; v < b.nv; v++) seen += b.vert[3 * v + 2] == 13.0 || b.vert[3 * v + 2] == 10.5;
    assert_int_equal(seen, 2);
    boundary_free(&b);
    /* a tolerance above the bumps' height merges over them */
    n = simplified(&t, 5, 4, &b, &rep);
    assert_true(n < 40);
    boundary_free(&b);
    ter_free(&t);
}

/* ---- structures ---- */

static const double cube_v[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                    {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
/* outward triangles */
static const int cube_f[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                                  {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};

/* Writes an ASCII PLY of the unit cube: faces flipped where flip[i], left out where skip[i],
 * plus `extra` extra lines of faces (count nextra). */
static void write_cube(const char *path, const int *flip, const int *skip, const char *extra,
                       int nextra) {
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    int nf = nextra;
    for (int i = 0; i < 12; i++) nf += !(skip && skip[i]);
    fprintf(f, "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
               "property float z\nelement face %d\nproperty list uchar int vertex_indices\n"
               "end_header\n", nf);
    for (int i = 0; i < 8; i++) fprintf(f, "%g %g %g\n", cube_v[i][0], cube_v[i][1], cube_v[i][2]);
    for (int i = 0; i < 12; i++) {
        if (skip && skip[i]) continue;
        if (flip && flip[i]) fprintf(f, "3 %d %d %d\n", cube_f[i][0], cube_f[i][2], cube_f[i][1]);
        else fprintf(f, "3 %d %d %d\n", cube_f[i][0], cube_f[i][1], cube_f[i][2]);
    }
    if (extra) fputs(extra, f);
    fclose(f);
}

/* A case with one structure over a 20 x 20 grid of 2 m cells. */
static void structure_case(case_t *c, ter_grid *t, const char *mesh, double x, double y, double z) {
    case_defaults(c);
    case_set_dim(c, 3);
    c->dx = 0.5;
    snprintf(c->path, sizeof c->path, "%s/case.ini", tmpdir);
    c->nstructures = 1;
    case_structure *s = &c->structures[0];
    memset(s, 0, sizeof *s);
    snprintf(s->name, sizeof s->name, "cube");
    s->line = 7;
    snprintf(s->mesh, sizeof s->mesh, "%s/%s", tmpdir, mesh);
    s->position[0] = x;
    s->position[1] = y;
    s->position[2] = z;
    s->scale = 1;
    grid(t, 20, 20, 499000, 4999000);
}

/* Signed volume of group g, origin-free: sum det(a, b, c) / 6 over centred coordinates. */
static double group_volume(const boundary_set *b, int g) {
    double o[3] = {0, 0, 0}, n = 0, vol = 0;
    for (size_t f = 0; f < b->nf; f++)
        if (b->group[f] == g)
            for (int i = 0; i < 3; i++, n++)
                for (int d = 0; d < 3; d++) o[d] += b->vert[3 * b->face[4 * f + i] + d];
    for (int d = 0; d < 3; d++) o[d] /= n;
    for (size_t f = 0; f < b->nf; f++) {
        if (b->group[f] != g) continue;
        double p[3][3];
        for (int i = 0; i < 3; i++)
            for (int d = 0; d < 3; d++) p[i][d] = b->vert[3 * b->face[4 * f + i] + d] - o[d];
        vol += (p[0][0] * (p[1][1] * p[2][2] - p[1][2] * p[2][1]) -
                p[0][1] * (p[1][0] * p[2][2] - p[1][2] * p[2][0]) +
                p[0][2] * (p[1][0] * p[2][1] - p[1][1] * p[2][0])) / 6;
    }
    return vol;
}

static void test_cube_flipped(void **state) {
    (void)state;
    int flip[12] = {0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    char path[128];
    snprintf(path, sizeof path, "%s/cube.ply", tmpdir);
    write_cube(path, flip, NULL, NULL, 0);
    case_t *c = malloc(sizeof *c);
    ter_grid t;
    structure_case(c, &t, "cube.ply", 499010, 4999010, 10);
    boundary_set b;
    boundary_init(&b, 3);
    perim_mesh_report rep;
    assert_int_equal(perim_structure(c, 0, &t, &b, &rep), 0);
    assert_int_equal(rep.faces_read, 12);
    assert_int_equal(rep.flipped, 3);
    assert_int_equal(rep.open_edges, 0);
    assert_int_equal(rep.degenerate, 0);
    assert_int_equal(rep.duplicates, 0);
    assert_int_equal(rep.shells, 1);
    assert_int_equal(rep.faces, 12);
    assert_near(rep.volume, 1.0, 1e-9);
    assert_int_equal(b.nf, 12);
    assert_int_equal(b.nv, 8);
    assert_near(group_volume(&b, 2), 1.0, 1e-9);
    for (size_t v = 0; v < b.nv; v++) {
        assert_true(b.vert[3 * v] == 10.0 || b.vert[3 * v] == 11.0);
        assert_true(b.vert[3 * v + 2] == 10.0 || b.vert[3 * v + 2] == 11.0);
    }
    boundary_free(&b);
    /* all flipped: turned outward as a whole */
    int all[12];
    for (int i = 0; i < 12; i++) all[i] = 1;
    write_cube(path, all, NULL, NULL, 0);
    boundary_init(&b, 3);
    assert_int_equal(perim_structure(c, 0, &t, &b, &rep), 0);
    assert_int_equal(rep.flipped, 12);
    assert_near(group_volume(&b, 2), 1.0, 1e-9);
    boundary_free(&b);
    ter_free(&t);
    free(c);
}

static void test_cube_repairs(void **state) {
    (void)state;
    char path[128];
    snprintf(path, sizeof path, "%s/cube2.ply", tmpdir);
    /* a duplicate (same set, other orientation), a repeated vertex, a zero-area face */
    write_cube(path, NULL, NULL, "3 0 1 2\n3 2 1 0\n3 0 0 3\n", 3);
    case_t *c = malloc(sizeof *c);
    ter_grid t;
    structure_case(c, &t, "cube2.ply", 499010, 4999010, 10);
    boundary_set b;
    boundary_init(&b, 3);
    perim_mesh_report rep;
    assert_int_equal(perim_structure(c, 0, &t, &b, &rep), 0);
    assert_int_equal(rep.faces, 12);
    assert_int_equal(rep.duplicates + rep.degenerate + (15 - rep.faces_read), 3);
    assert_int_equal(rep.open_edges, 0);
    assert_near(group_volume(&b, 2), 1.0, 1e-9);
    boundary_free(&b);
    /* a missing square side: 4 open edges, still consistent and outward */
    int skip[12] = {0, 0, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0};
    int flip[12] = {0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
    write_cube(path, flip, skip, NULL, 0);
    boundary_init(&b, 3);
    assert_int_equal(perim_structure(c, 0, &t, &b, &rep), 0);
    assert_int_equal(rep.open_edges, 4);
    assert_int_equal(rep.faces, 10);
    assert_int_equal(rep.flipped, 2);
    boundary_free(&b);
    ter_free(&t);
    free(c);
}

/* UTM-sized coordinates: local values exact to well under a millimetre. Rotation and scale. */
static void test_placement(void **state) {
    (void)state;
    char path[128];
    snprintf(path, sizeof path, "%s/box.ply", tmpdir);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
               "property float z\nelement face 4\nproperty list uchar int vertex_indices\n"
               "end_header\n0.25 0 0\n3.5 0 0\n0 1.75 0\n0 0 2.125\n"
               "3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 2\n");
    fclose(f);
    case_t *c = malloc(sizeof *c);
    ter_grid t;
    structure_case(c, &t, "box.ply", 500000, 5000000, 100);
    double gt[6] = {499000, 100, 0, 4999000 + 2000, 0, -100};
    memcpy(t.gt, gt, sizeof gt);
    boundary_set b;
    boundary_init(&b, 3);
    perim_mesh_report rep;
    assert_int_equal(perim_structure(c, 0, &t, &b, &rep), 0);
    assert_int_equal(b.nv, 4);
    double want[4][3] = {{1000.25, 1000, 100}, {1003.5, 1000, 100}, {1000, 1001.75, 100},
                         {1000, 1000, 102.125}};
    for (int i = 0; i < 4; i++) {
        int found = 0;
        for (size_t v = 0; v < b.nv; v++)
            found |= fabs(b.vert[3 * v] - want[i][0]) < 1e-6 &&
                     fabs(b.vert[3 * v + 1] - want[i][1]) < 1e-6 &&
                     fabs(b.vert[3 * v + 2] - want[i][2]) < 1e-6;
        if (!found) fail_msg("vertex %d (%g %g %g) not at its local place", i, want[i][0],
                             want[i][1], want[i][2]);
    }
    assert_true(group_volume(&b, 2) > 0);
    boundary_free(&b);
    /* 90 degrees counter-clockwise, scale 2: (3.5, 0, 0) -> (0, 7, 0) */
    c->structures[0].rotation = 90;
    c->structures[0].scale = 2;
    boundary_init(&b, 3);
    assert_int_equal(perim_structure(c, 0, &t, &b, &rep), 0);
    int found = 0;
    for (size_t v = 0; v < b.nv; v++)
        found |= fabs(b.vert[3 * v] - 1000) < 1e-6 && fabs(b.vert[3 * v + 1] - 1007) < 1e-6 &&
                 fabs(b.vert[3 * v + 2] - 100) < 1e-6;
    assert_true(found);
    assert_near(rep.volume, 8 * 3.25 * 1.75 * 2.125 / 6, 1e-9);
    assert_near(group_volume(&b, 2), rep.volume, 1e-9);
    boundary_free(&b);
    ter_free(&t);
    free(c);
}

static void test_structure_errors(void **state) {
    (void)state;
    char path[128];
    case_t *c = malloc(sizeof *c);
    ter_grid t;
    boundary_set b;
    perim_mesh_report rep;
    /* missing file */
    structure_case(c, &t, "nothere.ply", 499010, 4999010, 10);
    boundary_init(&b, 3);
    assert_int_equal(perim_structure(c, 0, &t, &b, &rep), -1);
    boundary_free(&b);
    /* not a mesh */
    snprintf(path, sizeof path, "%s/junk.ply", tmpdir);
    write_text(path, "this is not a mesh\n");
    snprintf(c->structures[0].mesh, sizeof c->structures[0].mesh, "%s", path);
    boundary_init(&b, 3);
    assert_int_equal(perim_structure(c, 0, &t, &b, &rep), -1);
    boundary_free(&b);
    /* no face left: only degenerate faces */
    snprintf(path, sizeof path, "%s/flat.ply", tmpdir);
    write_text(path, "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                     "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                     "end_header\n0 0 0\n1 0 0\n2 0 0\n3 0 1 2\n");
    snprintf(c->structures[0].mesh, sizeof c->structures[0].mesh, "%s", path);
    boundary_init(&b, 3);
    assert_int_equal(perim_structure(c, 0, &t, &b, &rep), -1);
    boundary_free(&b);
    /* outside the terrain: an error; partly outside: accepted */
    snprintf(path, sizeof path, "%s/cube3.ply", tmpdir);
    write_cube(path, NULL, NULL, NULL, 0);
    snprintf(c->structures[0].mesh, sizeof c->structures[0].mesh, "%s", path);
    c->structures[0].position[0] = 499100;
    boundary_init(&b, 3);
    assert_int_equal(perim_structure(c, 0, &t, &b, &rep), -1);
    boundary_free(&b);
    c->structures[0].position[0] = 499039.5;
    boundary_init(&b, 3);
    assert_int_equal(perim_structure(c, 0, &t, &b, &rep), 0);
    boundary_free(&b);
    ter_free(&t);
    free(c);
}

/* ---- the whole build and the file ---- */

static void test_build_and_write(void **state) {
    (void)state;
    char path[128], out[128];
    snprintf(path, sizeof path, "%s/cube4.ply", tmpdir);
    write_cube(path, NULL, NULL, NULL, 0);
    case_t *c = malloc(sizeof *c);
    ter_grid t;
    structure_case(c, &t, "cube4.ply", 499010, 4999010, 10);
    c->structures[0].slip = 1;
    t.z[3 * 20 + 4] = NAN;
    t.crs_wkt = strdup("LOCAL_CS[\"test\"]");
    c->perimeter.slip = 0;
    c->perimeter.nodata_walls = 1;
    c->perimeter.wall_height = 0; /* default 10 dx */
    /* the case file and the terrain must exist for the inputs lines */
    snprintf(c->path, sizeof c->path, "%s/case.ini", tmpdir);
    write_text(c->path, "; test\n");
    boundary_set b;
    perim_report rep;
    assert_int_equal(perimeter_build(c, &t, "terrain.h5", NULL, &b, &rep), 0);
    assert_int_equal(rep.nmesh, 1);
    assert_int_equal(rep.wall_faces, 4);
    assert_near(rep.wall_top, 10 + 5, 1e-12);
    assert_int_equal(count_group(&b, 0), 2 * 19 * 19 - 4);
    assert_int_equal(count_group(&b, 2), 12);
    for (size_t i = 0; i < b.nf; i++) assert_int_equal(b.slip[i], b.group[i] == 2);
    snprintf(out, sizeof out, "%s/boundary.h5", tmpdir);
    assert_int_equal(perimeter_write(out, c, &t, "terrain", c->path, &b), 0);
    boundary_set r;
    assert_int_equal(boundary_read_file(out, &r), 0);
    assert_int_equal(r.nf, b.nf);
    assert_int_equal(r.nv, b.nv);
    assert_memory_equal(r.vert, b.vert, 3 * b.nv * sizeof *b.vert);
    boundary_free(&r);
    hid_t h = h5f_open(out, "boundary", BOUNDARY_SCHEMA_VERSION);
    assert_true(h >= 0);
    char *inputs = NULL, *crs = NULL;
    double origin[3];
    assert_int_equal(h5f_attr_get_str(h, ".", "inputs", &inputs), 0);
    assert_int_equal(h5f_attr_get_str(h, ".", "crs_wkt", &crs), 0);
    assert_int_equal(h5f_attr_get_f64(h, ".", "origin", origin, 3), 0);
    h5f_close(h);
    assert_non_null(strstr(inputs, "terrain sha="));
    assert_non_null(strstr(inputs, "case sha="));
    assert_non_null(strstr(inputs, "structure:cube sha="));
    assert_string_equal(crs, "LOCAL_CS[\"test\"]");
    assert_near(origin[0], 499000, 0);
    assert_near(origin[1], 4999000, 0);
    free(inputs);
    free(crs);
    /* the report names the mesh and its counts */
    char *text = NULL;
    size_t len = 0;
    FILE *m = open_memstream(&text, &len);
    perimeter_report_print(m, &rep);
    fclose(m);
    assert_non_null(strstr(text, "structure cube"));
    assert_non_null(strstr(text, "0 flipped"));
    assert_non_null(strstr(text, "4 NODATA wall faces"));
    free(text);
    boundary_free(&b);
    /* a 2D case is refused */
    c->dim = 2;
    assert_int_equal(perimeter_build(c, &t, "terrain.h5", NULL, &b, &rep), -1);
    ter_free(&t);
    free(c);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_grid_4x4),
        cmocka_unit_test(test_diagonal),
        cmocka_unit_test(test_nan_walls),
        cmocka_unit_test(test_nan_edge_corner),
        cmocka_unit_test(test_no_valid_cell),
        cmocka_unit_test(test_simplify_flat_tilted),
        cmocka_unit_test(test_simplify_bumpy),
        cmocka_unit_test(test_simplify_mixed),
        cmocka_unit_test(test_cube_flipped),
        cmocka_unit_test(test_cube_repairs),
        cmocka_unit_test(test_placement),
        cmocka_unit_test(test_structure_errors),
        cmocka_unit_test(test_build_and_write),
    };
    return cmocka_run_group_tests(tests, group_setup, tmpdir_teardown);
}
