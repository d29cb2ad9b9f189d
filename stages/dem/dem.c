/* dem: DEM -> terrain grid with GDAL (see dem.h). */
#include "dem.h"

#include <cpl_conv.h>
#include <cpl_error.h>
#include <inttypes.h>
#include <gdal.h>
#include <gdal_alg.h>
#include <math.h>
#include <ogr_srs_api.h>
#include <stdlib.h>
#include <string.h>

#include "../../common/log.h"
#include "../../common/vector.h"
#include "manning.h"
#include "raster.h"

#define DEM_MAX_CELLS 2000000000.0 /* refuse grids beyond this (memory) */

typedef struct {
    const case_terrain *t;
    const char *cpath;          /* case file, for messages */
    raster_src src;             /* the DEM */
    OGRSpatialReferenceH tsrs;  /* target CRS (owned) */
    char *twkt;                 /* CPLMalloc'ed WKT */
    int reproject;              /* target differs from source */
    raster_geom sg;             /* the DEM's extent and cells in the target CRS */
    double cell;                /* output cell */
    double gt[6];               /* output geotransform */
    size_t nx, ny;
} dem_ctx;

/* ---- 1. the target CRS (after raster_open of the DEM) ---- */

/* The WGS 84 UTM zone (EPSG 326zz north, 327zz south) of the centre of a geographic DEM. */
static OGRSpatialReferenceH dem_utm(const dem_ctx *x) {
    double lon = x->src.gt[0] + 0.5 * x->src.nx * x->src.gt[1] + 0.5 * x->src.ny * x->src.gt[2];
    double lat = x->src.gt[3] + 0.5 * x->src.nx * x->src.gt[4] + 0.5 * x->src.ny * x->src.gt[5];
    int zone = (int)floor((lon + 180.0) / 6.0) + 1;
    zone = zone < 1 ? 1 : zone > 60 ? 60 : zone;
    OGRSpatialReferenceH u = OSRNewSpatialReference(NULL);
    if (OSRImportFromEPSG(u, (lat < 0 ? 32700 : 32600) + zone) != OGRERR_NONE) {
        log_error("%s: cannot build the UTM zone %d%c CRS for its centre (%.4f, %.4f): %s",
                  x->t->dem, zone, lat < 0 ? 'S' : 'N', lon, lat, raster_gdal_msg());
        OSRDestroySpatialReference(u);
        return NULL;
    }
    return u;
}

static int dem_target_crs(dem_ctx *x) {
    const char *crs = x->t->crs;
    int line = x->t->line;
    if (!*crs || strcmp(crs, "auto") == 0) {
        if (OSRIsGeographic(x->src.srs)) {
            if (!(x->tsrs = dem_utm(x))) return -1;
        } else if (OSRIsProjected(x->src.srs) || OSRIsLocal(x->src.srs)) {
            x->tsrs = OSRClone(x->src.srs);
        } else {
            log_error("%s: its CRS (%s) is neither projected nor geographic; set [terrain] crs "
                      "(%s:%d)", x->t->dem, raster_srs_name(x->src.srs), x->cpath, line);
            return -1;
        }
    } else {
        x->tsrs = OSRNewSpatialReference(NULL);
        if (OSRSetFromUserInput(x->tsrs, crs) != OGRERR_NONE) {
            log_error("%s:%d: [terrain] crs: cannot understand '%s': %s", x->cpath, line, crs,
                      raster_gdal_msg());
            return -1;
        }
    }
    OSRSetAxisMappingStrategy(x->tsrs, OAMS_TRADITIONAL_GIS_ORDER);
    const char *unit = NULL;
    double f = OSRGetLinearUnits(x->tsrs, (char **)&unit);
    if (OSRIsGeographic(x->tsrs) || !(OSRIsProjected(x->tsrs) || OSRIsLocal(x->tsrs))) {
        log_error("%s:%d: [terrain] crs: the target CRS (%s) is not projected; the solver needs "
                  "metres (crs = auto picks the UTM zone)", x->cpath, line,
                  raster_srs_name(x->tsrs));
        return -1;
    }
    if (fabs(f - 1.0) > 1e-9) {
        log_error("%s:%d: [terrain] crs: the target CRS (%s) has units of %s (%g m); the solver "
                  "needs metres", x->cpath, line, raster_srs_name(x->tsrs), unit ? unit : "?", f);
        return -1;
    }
    x->reproject = !raster_same_frame(x->src.srs, x->tsrs);
    x->twkt = raster_wkt(x->reproject ? x->tsrs : x->src.srs);
    if (!x->twkt) {
        log_error("%s:%d: [terrain] crs: cannot write the target CRS (%s) as WKT: %s", x->cpath,
                  line, raster_srs_name(x->tsrs), raster_gdal_msg());
        return -1;
    }
    return 0;
}

/* ---- 2. the output grid ---- */

/* Snaps v to the lattice a + k cell: down (dir < 0) or up; 1e-9 cells of slack keep exact
 * multiples where they are. */
static double dem_snap(double v, double a, double cell, int dir) {
    double k = (v - a) / cell;
    return a + (dir < 0 ? floor(k + 1e-9) : ceil(k - 1e-9)) * cell;
}

static int dem_layout(dem_ctx *x) {
    const case_terrain *t = x->t;
    x->cell = t->cell > 0 ? t->cell : x->reproject ? x->sg.sug_cell : fmin(x->sg.scx, x->sg.scy);
    if (!(x->cell > 0) || !isfinite(x->cell)) {
        log_error("%s: cannot find a cell size (got %g); set [terrain] cell", t->dem, x->cell);
        return -1;
    }
    const double *E = x->sg.ext;
    double box[4] = {E[0], E[1], E[2], E[3]};
    /* a cell wider than the DEM leaves no cell centre on it: every cell would read NODATA */
    if (t->cell > 0 && x->cell > fmax(E[2] - E[0], E[3] - E[1])) {
        log_error("%s:%d: [terrain] cell = %g m is wider than the DEM %s (%.3f x %.3f m in %s)",
                  x->cpath, t->line, x->cell, t->dem, E[2] - E[0], E[3] - E[1],
                  raster_srs_name(x->tsrs));
        return -1;
    }
    if (t->has_clip) {
        const double *c = t->clip;
        if (c[2] <= E[0] || c[0] >= E[2] || c[3] <= E[1] || c[1] >= E[3]) {
            log_error("%s:%d: [terrain] clip %.3f %.3f %.3f %.3f does not overlap the DEM %s "
                      "(extent %.3f %.3f %.3f %.3f in %s)", x->cpath, t->line, c[0], c[1], c[2],
                      c[3], t->dem, E[0], E[1], E[2], E[3], raster_srs_name(x->tsrs));
            return -1;
        }
        memcpy(box, c, sizeof box);
    }
    /* without reprojection the lattice goes through the DEM's corner, otherwise through 0 */
    double ax = x->reproject ? 0 : x->src.gt[0], ay = x->reproject ? 0 : x->src.gt[3];
    double x0 = dem_snap(box[0], ax, x->cell, -1), x1 = dem_snap(box[2], ax, x->cell, 1);
    double y0 = dem_snap(box[1], ay, x->cell, -1), y1 = dem_snap(box[3], ay, x->cell, 1);
    double nx = round((x1 - x0) / x->cell), ny = round((y1 - y0) / x->cell);
    if (nx < 1 || ny < 1 || nx * ny > DEM_MAX_CELLS) {
        log_error("%s: the output grid would be %.0f x %.0f cells of %g m; raise [terrain] cell "
                  "or clip (%s:%d)", t->dem, nx, ny, x->cell, x->cpath, t->line);
        return -1;
    }
    x->nx = (size_t)nx;
    x->ny = (size_t)ny;
    double gt[6] = {x0, x->cell, 0, y1, 0, -x->cell};
    memcpy(x->gt, gt, sizeof gt);
    return 0;
}

/* ---- 3. NODATA ---- */

static int64_t dem_count_nan(const ter_grid *g) {
    int64_t n = 0;
    for (size_t i = 0; i < g->nx * g->ny; i++) n += isnan(g->z[i]) != 0;
    return n;
}

/* GDALFillNodata (inverse-distance interpolation from the edges of each hole, up to
 * fill_distance cells, no smoothing) on the grid itself, with an explicit validity mask. */
static int dem_fill(const dem_ctx *x, GDALDatasetH ds, ter_grid *g) {
    int64_t before = dem_count_nan(g);
    if (x->t->fill_distance <= 0 || before == 0) return 0;
    GDALDriverH mem = GDALGetDriverByName("MEM");
    GDALDatasetH mds = GDALCreate(mem, "", (int)g->nx, (int)g->ny, 1, GDT_Byte, NULL);
    uint8_t *m = malloc(g->nx * g->ny);
    int rc = -1;
    if (!mds || !m) {
        log_error("%s: cannot create the NODATA mask: %s", x->t->dem, raster_gdal_msg());
        goto out;
    }
    for (size_t i = 0; i < g->nx * g->ny; i++) m[i] = isnan(g->z[i]) ? 0 : 255;
    GDALRasterBandH mb = GDALGetRasterBand(mds, 1);
    if (GDALRasterIO(mb, GF_Write, 0, 0, (int)g->nx, (int)g->ny, m, (int)g->nx, (int)g->ny,
                     GDT_Byte, 0, 0) != CE_None ||
        GDALFillNodata(GDALGetRasterBand(ds, 1), mb, x->t->fill_distance, 0, 0, NULL, NULL,
                       NULL) != CE_None) {
        log_error("%s: filling NODATA cells failed: %s", x->t->dem, raster_gdal_msg());
        goto out;
    }
    GDALFlushCache(ds);
    g->nodata_filled = before - dem_count_nan(g);
    rc = 0;
out:
    free(m);
    if (mds) GDALClose(mds);
    return rc;
}

/* Cells whose centre lies outside the study-area polygons become NaN; any NaN left inside is an
 * error naming the first one. */
static int dem_study_area(const dem_ctx *x, ter_grid *g) {
    const char *sa = x->t->study_area;
    vec_layer L;
    if (vec_read(sa, x->twkt, &L) < 0) return -1;
    uint8_t *in = calloc(g->nx * g->ny, 1);
    int rc = -1;
    if (!in) {
        log_error("%s: out of memory", sa);
        goto out;
    }
    for (size_t i = 0; i < L.n; i++) {
        if (L.f[i].type != VEC_POLYGON) {
            char lab[128];
            vec_label(&L, i, lab, sizeof lab);
            log_error("%s: feature %s: a study area must be polygons", sa, lab);
            goto out;
        }
        if (vec_rasterize(&L, i, 0, g, in, 1) < 0) goto out;
    }
    int64_t bad = 0;
    size_t first = 0;
    for (size_t i = 0; i < g->nx * g->ny; i++) {
        if (!in[i]) g->z[i] = NAN;
        else if (isnan(g->z[i]) && bad++ == 0) first = i;
    }
    if (bad) {
        double X, Y;
        ter_cell_centre(g, first / g->nx, first % g->nx, &X, &Y);
        log_error("%s: %" PRId64 " NODATA cells inside the study area %s, e.g. at %.3f %.3f; raise "
                  "fill_distance or fix the DEM", x->t->dem, bad, sa, X, Y);
        goto out;
    }
    rc = 0;
out:
    free(in);
    vec_free(&L);
    return rc;
}

static void dem_warn_left(const dem_ctx *x, const ter_grid *g) {
    if (g->nodata_left == 0) return;
    size_t i = 0;
    while (!isnan(g->z[i])) i++;
    double X, Y;
    ter_cell_centre(g, i / g->nx, i % g->nx, &X, &Y);
    log_warn("%s: %" PRId64 " NODATA cells left after filling, e.g. at %.3f %.3f; later stages "
             "treat them as walls (raise fill_distance or give a study_area)", x->t->dem,
             g->nodata_left, X, Y);
}

/* ---- the whole stage ---- */


#define DEM_Z_MAX 1e5 /* m: beyond +-100 km a value is no elevation */

/* Refuses a grid cell whose value is not an elevation: infinite, or beyond +-DEM_Z_MAX (a
 * nodata value the file does not declare, as 3.4e38 in a float raster), naming the first such
 * cell and its map place. NODATA cells (NaN) pass. 0, or -1 after log_error. */
static int dem_check_values(const dem_ctx *x, const ter_grid *g) {
    for (size_t r = 0; r < g->ny; r++)
        for (size_t c = 0; c < g->nx; c++) {
            double z = g->z[r * g->nx + c];
            if (isnan(z) || fabs(z) <= DEM_Z_MAX) continue;
            double X, Y;
            ter_cell_centre(g, r, c, &X, &Y);
            log_error("%s: cell (row %zu, column %zu) at map (%.2f, %.2f) holds %g m, not an "
                      "elevation: a nodata value the file does not declare? (gdal_translate "
                      "-a_nodata sets it)",
                      x->t->dem, r, c, X, Y, z);
            return -1;
        }
    return 0;
}

/* The DEM's values on the output grid: copied exactly when neither CRS nor cell change, else
 * warped; then the holes filled. */
static int dem_values(dem_ctx *x, ter_grid *g) {
    int copy = !x->reproject && raster_aligned(&x->src, x->gt);
    GDALDatasetH ds = raster_mem(x->t->dem, g->z, g->nx, g->ny, x->gt, x->twkt);
    if (!ds) return -1;
    const char *alg = "copy";
    int rc = copy ? raster_copy(&x->src, x->gt, g->nx, g->ny, g->z)
                  : raster_warp(&x->src, ds,
                                raster_alg(x->t->resample, x->cell, x->sg.scx, x->sg.scy, &alg));
    GDALFlushCache(ds); /* warped blocks into g->z */
    if (rc == 0 && dem_count_nan(g) == (int64_t)(g->nx * g->ny)) {
        log_error("%s: the output grid holds no terrain (every cell NODATA)", x->t->dem);
        rc = -1;
    }
    if (rc == 0) rc = dem_check_values(x, g);
    if (rc == 0) rc = dem_fill(x, ds, g);
    GDALClose(ds);
    if (rc == 0 && !copy && x->reproject)
        log_info("%s: %s -> %s, %s resampling to %g m cells", x->t->dem,
                 raster_srs_name(x->src.srs), raster_srs_name(x->tsrs), alg, x->cell);
    else if (rc == 0 && !copy)
        log_info("%s: %s resampling from %g x %g m to %g m cells", x->t->dem, alg, x->sg.scx,
                 x->sg.scy, x->cell);
    return rc;
}

static int dem_grid(dem_ctx *x, ter_grid *g) {
    if (raster_open(&x->src, x->t->dem, "DEM") < 0 || dem_target_crs(x) < 0 ||
        raster_geometry(&x->src, x->twkt, x->reproject, &x->sg) < 0 || dem_layout(x) < 0 ||
        ter_alloc(g, x->nx, x->ny, x->gt) < 0)
        return -1;
    return dem_values(x, g);
}

/* The grid's CRS strings and local origin, once its values are final. */
static int dem_finish(const dem_ctx *x, ter_grid *g) {
    const case_terrain *t = x->t;
    g->nodata_left = dem_count_nan(g);
    if (!t->study_area[0]) dem_warn_left(x, g);
    if (t->has_origin) memcpy(g->origin, t->origin, sizeof g->origin);
    else {
        g->origin[0] = g->gt[0];
        g->origin[1] = g->gt[3] + (double)g->ny * g->gt[5];
        g->origin[2] = 0;
    }
    g->crs_wkt = strdup(x->twkt);
    g->source_crs_wkt = strdup(x->src.wkt);
    if (!g->crs_wkt || !g->source_crs_wkt) {
        log_error("%s: out of memory", t->dem);
        return -1;
    }
    return 0;
}

static void dem_ctx_free(dem_ctx *x) {
    raster_close(&x->src);
    if (x->tsrs) OSRDestroySpatialReference(x->tsrs);
    CPLFree(x->twkt);
}

int dem_build(const case_terrain *t, const char *case_path, ter_grid *g) {
    memset(g, 0, sizeof *g);
    static int registered = 0;
    if (!registered) {
        GDALAllRegister();
        registered = 1;
    }
    CPLPushErrorHandler(raster_cpl_handler);
    CPLErrorReset();
    dem_ctx x = {.t = t, .cpath = case_path && *case_path ? case_path : "case"};
    int rc = dem_grid(&x, g);
    if (rc == 0 && t->study_area[0]) rc = dem_study_area(&x, g);
    if (rc == 0) rc = dem_finish(&x, g);
    if (rc == 0 && t->manning_map[0]) rc = manning_build(t, x.cpath, g);
    dem_ctx_free(&x);
    CPLPopErrorHandler();
    if (rc < 0) ter_free(g);
    return rc;
}

void dem_summary(const ter_grid *g, const char *out) {
    double lo = INFINITY, hi = -INFINITY;
    for (size_t i = 0; i < g->nx * g->ny; i++)
        if (!isnan(g->z[i])) {
            lo = fmin(lo, g->z[i]);
            hi = fmax(hi, g->z[i]);
        }
    OGRSpatialReferenceH s = OSRNewSpatialReference(g->crs_wkt);
    log_info("%zu x %zu cells of %g m, %s, extent %.3f %.3f %.3f %.3f, z %.3f .. %.3f m, "
             "%" PRId64 " NODATA cells filled, %" PRId64 " left -> %s", g->nx, g->ny, g->gt[1],
             raster_srs_name(s), g->gt[0], g->gt[3] + (double)g->ny * g->gt[5],
             g->gt[0] + (double)g->nx * g->gt[1], g->gt[3], lo, hi, g->nodata_filled,
             g->nodata_left, out);
    if (s) OSRDestroySpatialReference(s);
}
