/* Test helper of tests/stage/maxfields_*.sh (compiled by the scripts against build/libspate.a):
 * writes a tiny grids.h5 with known values.
 *   maxfields_mkgrids OUT.h5 [noseries | hazard | wide]
 *   maxfields_mkgrids --dump GRIDS.h5 FIELD   one value per line, row-major ("nan" for NaN);
 *       FIELD is a dataset name of /grids (max_depth, ...), depth:K or q:K (|q| at series time K)
 * Grid: 6 x 4 cells of 10 m, west edge 500000, north edge 5000040, EPSG:32632, threshold 0.05 m,
 * series at t = 10, 20, 30 s. Terrain z = 100 + column; cell (row 0, col 0) has no terrain.
 * Depths d and unit discharges (qx, qy) per time:
 *   A (row 1, col 1): d 0.2 0.6 0.4, q (0.1,0) (0.6,0.8) (0.2,0)  -> HR max 1.8 (significant)
 *   B (row 2, col 3): d 1.0 1.5 0.8, q (0.5,0) (3,0) (0.4,0)      -> HR max 4.75 (extreme)
 *   C (row 0, col 2): d 0.02 0.1 0.3, q (0,0) (0.05,0) (0,0.05)   -> HR max 0.70 (low)
 *   D (row 3, col 0): d 0.01 0.02 0.01, q 0                       -> never wet (class 0)
 *   E (row 3, col 5): dry throughout
 *   others: d 0.05 0.10 0.15, q (0.01 (k+1), 0)                   -> HR max 0.105 (low)
 * The running fields are those of the samples: max_depth, max_q, max_speed (|q|/d),
 * max_level (z + max_depth), arrival (first d >= 0.05), t_max_depth, wet_duration (10 s per
 * sample with d >= 0.05); the cell without terrain is NaN in every field. With "noseries" the
 * file has the fields and no series. With "hazard" cell A's max_hazard (the solver's running
 * maximum, between series times) is 2.5, above its series maximum 1.8; elsewhere it is 0. With
 * "wide" the grid has 40 columns (one COG overview level by spate-maxfields' rule), the cells of
 * columns 6 to 39 like the "others". */
#include <math.h>
#include <cpl_conv.h>
#include <ogr_srs_api.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grids.h"
#include "log.h"

#define NY 4
#define NX_MAX 40
#define NC_MAX (NX_MAX * NY)

static void cell_series(int r, int c, int k, float *d, float *qx, float *qy) {
    static const float A[3][3] = {{0.2f, 0.1f, 0}, {0.6f, 0.6f, 0.8f}, {0.4f, 0.2f, 0}};
    static const float B[3][3] = {{1.0f, 0.5f, 0}, {1.5f, 3.0f, 0}, {0.8f, 0.4f, 0}};
    static const float C[3][3] = {{0.02f, 0, 0}, {0.1f, 0.05f, 0}, {0.3f, 0, 0.05f}};
    static const float D[3] = {0.01f, 0.02f, 0.01f};
    const float *v = NULL;
    if (r == 1 && c == 1) v = A[k];
    else if (r == 2 && c == 3) v = B[k];
    else if (r == 0 && c == 2) v = C[k];
    if (v) {
        *d = v[0];
        *qx = v[1];
        *qy = v[2];
    } else if (r == 3 && c == 0) {
        *d = D[k];
        *qx = *qy = 0;
    } else if ((r == 3 && c == 5) || (r == 0 && c == 0)) {
        *d = *qx = *qy = 0;
    } else {
        *d = 0.05f * (float)(k + 1);
        *qx = 0.01f * (float)(k + 1);
        *qy = 0;
    }
}

/* Prints a field of a grids file read back with grd_read_file. */
static int dump(const char *path, const char *field) {
    grd_set g;
    if (grd_read_file(path, &g) < 0) return 1;
    size_t nc = g.nx * g.ny, k = 0;
    int f = -1, rc = 0;
    for (int j = 0; j < GRD_NFIELDS; j++)
        if (strcmp(field, grd_field_names[j]) == 0) f = j;
    int depth = strncmp(field, "depth:", 6) == 0, q = strncmp(field, "q:", 2) == 0;
    if (depth || q) k = strtoul(strchr(field, ':') + 1, NULL, 10);
    if (f < 0 && !((depth || q) && k < g.nt)) {
        fprintf(stderr, "maxfields_mkgrids: no field '%s'\n", field);
        rc = 2;
    }
    for (size_t i = 0; rc == 0 && i < nc; i++) {
        double v = f >= 0 ? g.field[f][i]
                   : depth ? g.depth[k * nc + i] : hypot(g.qx[k * nc + i], g.qy[k * nc + i]);
        if (isnan(v)) printf("nan\n");
        else printf("%.9g\n", v);
    }
    grd_free(&g);
    return rc;
}

int main(int argc, char **argv) {
    log_init("mkgrids");
    if (argc == 4 && strcmp(argv[1], "--dump") == 0) return dump(argv[2], argv[3]);
    if (argc < 2) {
        fprintf(stderr, "usage: maxfields_mkgrids OUT.h5 [noseries | hazard | wide]\n");
        return 2;
    }
    const char *mode = argc > 2 ? argv[2] : "";
    int series = strcmp(mode, "noseries") != 0, nx = strcmp(mode, "wide") == 0 ? NX_MAX : 6;
    const double gt[6] = {500000, 10, 0, 5000040, 0, -10};
    grd_set g;
    if (grd_alloc(&g, (size_t)nx, NY, gt) < 0) return 1;
    if (strcmp(mode, "hazard") == 0) g.field[GRD_MAX_HAZARD][1 * nx + 1] = 2.5;
    OGRSpatialReferenceH s = OSRNewSpatialReference(NULL);
    char *wkt = NULL;
    if (OSRImportFromEPSG(s, 32632) != OGRERR_NONE || OSRExportToWkt(s, &wkt) != OGRERR_NONE) {
        fprintf(stderr, "maxfields_mkgrids: cannot make EPSG:32632\n");
        return 1;
    }
    g.crs_wkt = strdup(wkt);
    CPLFree(wkt);
    OSRDestroySpatialReference(s);
    g.origin[0] = 500000;
    g.origin[1] = 5000000;
    g.threshold = 0.05;
    static float d[3][NC_MAX], qx[3][NC_MAX], qy[3][NC_MAX];
    for (int r = 0; r < NY; r++)
        for (int c = 0; c < nx; c++) {
            int i = r * nx + c;
            if (r == 0 && c == 0)
                for (int j = 0; j < GRD_NFIELDS; j++) g.field[j][i] = NAN;
            else
                g.field[GRD_TERRAIN_Z][i] = 100 + c;
            for (int k = 0; k < 3; k++) {
                cell_series(r, c, k, &d[k][i], &qx[k][i], &qy[k][i]);
                if (r == 0 && c == 0) continue;
                double t = 10.0 * (k + 1), q = hypot(qx[k][i], qy[k][i]);
                double *f[GRD_NFIELDS];
                for (int j = 0; j < GRD_NFIELDS; j++) f[j] = &g.field[j][i];
                if (d[k][i] > *f[GRD_MAX_DEPTH]) {
                    *f[GRD_MAX_DEPTH] = d[k][i];
                    *f[GRD_T_MAX_DEPTH] = t;
                    *f[GRD_MAX_LEVEL] = *f[GRD_TERRAIN_Z] + d[k][i];
                }
                if (q > *f[GRD_MAX_Q]) *f[GRD_MAX_Q] = q;
                if (d[k][i] > 0 && q / d[k][i] > *f[GRD_MAX_SPEED]) *f[GRD_MAX_SPEED] = q / d[k][i];
                if (d[k][i] >= 0.05f) {
                    if (isnan(*f[GRD_ARRIVAL])) *f[GRD_ARRIVAL] = t;
                    *f[GRD_WET_DURATION] += 10;
                }
            }
        }
    if (series)
        for (int k = 0; k < 3; k++)
            if (grd_append(&g, 10.0 * (k + 1), d[k], qx[k], qy[k]) < 0) return 1;
    int rc = grd_write_file(argv[1], &g, "test sha=0\n") == 0 ? 0 : 1;
    grd_free(&g);
    return rc;
}
