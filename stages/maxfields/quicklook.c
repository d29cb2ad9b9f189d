/* quicklook: the PNG previews of spate-maxfields (see quicklook.h).
 * The hillshade and the colour scales are GDAL's DEM processing on MEM rasters, the frame, text
 * and legend cairo's (its simple text API with DejaVu Sans through fontconfig: the labels are
 * short ASCII; pango would be the step up for shaped text). Kept in C: the blend of the colours
 * over the hillshade (ql_over: GDAL 3.6 has no raster blend, `gdal raster blend` is 3.11) and
 * the layout. */
#include "quicklook.h"

#include <cairo.h>
#include <cpl_conv.h>
#include <cpl_error.h>
#include <cpl_vsi.h>
#include <gdal.h>
#include <gdal_utils.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../common/log.h"

#define QL_MAP_W 800          /* the framed map fits in this box (px) */
#define QL_MAP_H 600
#define QL_PAD 16
#define QL_TITLE_H 44
#define QL_BOTTOM_H 48
#define QL_LEGEND_W 260       /* at least; wider for long class labels */
#define QL_FONT "DejaVu Sans" /* Debian's fonts-dejavu-core (tools/deps.sh), found by fontconfig */
#define QL_TITLE_PX 24.0
#define QL_LABEL_PX 15.0
/* opacity of the field's colours over the hillshade: the relief stays visible under the water */
#define QL_OPACITY 0.8

/* ColorBrewer ramps (colorbrewer2.org, 5 classes), spread evenly over the colour scale */
static const uint8_t ql_stops[MXF_NRAMPS][5][3] = {
    {{222, 235, 247}, {158, 202, 225}, {66, 146, 198}, {8, 81, 156}, {8, 48, 107}},     /* Blues */
    {{255, 255, 178}, {254, 204, 92}, {253, 141, 60}, {240, 59, 32}, {189, 0, 38}},     /* YlOrRd */
    {{215, 25, 28}, {253, 174, 97}, {255, 255, 191}, {171, 217, 233}, {44, 123, 182}}, /* Spectral */
};

/* QL_DRY is the hillshade's grey of flat ground (gdaldem's 181 through ql_grey); legend colours
 * are shown over it, as the field's colours lie over flat wet ground */
static const uint8_t QL_WHITE[3] = {255, 255, 255}, QL_NOTERRAIN[3] = {236, 236, 236},
                     QL_DRY[3] = {210, 210, 210};

/* ---- in-memory rasters and GDAL's DEM processing ---- */

/* A MEM raster of w x h pixels and nb bands holding a copy of `data` (type dt, the bands
 * interleaved per pixel, rows top down), with geotransform gt when not NULL. NULL after a
 * CPLError. */
static GDALDatasetH ql_mem(int w, int h, int nb, GDALDataType dt, const void *data,
                           const double *gt) {
    GDALDatasetH m = GDALCreate(GDALGetDriverByName("MEM"), "", w, h, nb, dt, NULL);
    if (!m) return NULL;
    int sz = GDALGetDataTypeSizeBytes(dt);
    if (GDALDatasetRasterIO(m, GF_Write, 0, 0, w, h, (void *)data, w, h, dt, nb, NULL, nb * sz,
                            w * nb * sz, sz) != CE_None ||
        (gt && GDALSetGeoTransform(m, (double *)gt) != CE_None)) {
        GDALClose(m);
        return NULL;
    }
    return m;
}

/* gdaldem `what` ("hillshade", "color-relief" with the colour file `colours`) of src with the
 * options `args` (NULL-terminated, at most 4), into a MEM raster whose first nb Byte bands are
 * read into `out`, interleaved per pixel. Returns 0, or -1 after a CPLError. */
static int ql_dem(GDALDatasetH src, const char *what, const char *colours, char *const *args,
                  int nb, uint8_t *out) {
    char *argv[7] = {"-of", "MEM"};
    for (int k = 0; k < 4 && args[k]; k++) argv[2 + k] = args[k];
    GDALDEMProcessingOptions *o = GDALDEMProcessingOptionsNew(argv, NULL);
    GDALDatasetH d = o ? GDALDEMProcessing("", src, what, colours, o, NULL) : NULL;
    GDALDEMProcessingOptionsFree(o);
    if (!d) return -1;
    int w = GDALGetRasterXSize(d), h = GDALGetRasterYSize(d);
    CPLErr e = GDALDatasetRasterIO(d, GF_Read, 0, 0, w, h, out, w, h, GDT_Byte, nb, NULL, nb,
                                   nb * w, 1);
    GDALClose(d);
    return e == CE_None ? 0 : -1;
}

/* Grey hillshade of l's terrain, one byte per cell: gdaldem's 1..255 (Horn's slope and aspect,
 * sun from the north-west at 45 degrees; -compute_edges shades the border and the cells next to
 * missing terrain too), 0 where there is no terrain. Returns 0, or -1 after a CPLError. */
static int ql_shade(const mxf_look *l, uint8_t *shade) {
    GDALDatasetH t = ql_mem((int)l->nx, (int)l->ny, 1, GDT_Float64, l->terrain, l->gt);
    if (!t || GDALSetRasterNoDataValue(GDALGetRasterBand(t, 1), NAN) != CE_None) {
        if (t) GDALClose(t);
        return -1;
    }
    char *args[] = {"-compute_edges", NULL};
    int rc = ql_dem(t, "hillshade", NULL, args, 1, shade);
    GDALClose(t);
    return rc;
}

/* Writes l's colour table for gdaldem color-relief into the GDAL file `path`: the five stops of
 * its ramp at even steps from vmin to vmax (GDAL interpolates between them and gives values
 * outside the end colours), and NaN (nodata) transparent; or one entry per drawn class and
 * transparent ones at 0 and nclass, for -nearest_color_entry (values from nclass up, such as
 * 255 = no terrain, take the nearest, transparent). -exact_color_entry would say it more
 * directly but GDAL 3.6 misses entries with it (OSGeo/gdal#10596, fixed in 3.9.2).
 * Returns 0, or -1 after a CPLError. */
static int ql_colour_file(const char *path, const mxf_look *l) {
    VSILFILE *f = VSIFOpenL(path, "w");
    if (!f) return -1;
    if (l->cls) {
        VSIFPrintfL(f, "0 0 0 0 0\n%d 0 0 0 0\n", l->nclass);
        for (int k = 1; k < l->nclass; k++)
            VSIFPrintfL(f, "%d %d %d %d 255\n", k, l->class_rgb[k][0], l->class_rgb[k][1],
                        l->class_rgb[k][2]);
    } else {
        for (int k = 0; k < 5; k++) {
            const uint8_t *c = ql_stops[l->ramp][k];
            VSIFPrintfL(f, "%.17g %d %d %d 255\n", (1 - k / 4.0) * l->vmin + k / 4.0 * l->vmax,
                        c[0], c[1], c[2]);
        }
        VSIFPrintfL(f, "nv 0 0 0 0\n");
    }
    return VSIFCloseL(f) == 0 ? 0 : -1;
}

/* RGBA colours of w x h values (Float32 of a field with NaN = none, or Byte classes) by l's
 * colour table (ql_colour_file), through gdaldem color-relief. Returns 0, or -1 after a
 * CPLError. */
static int ql_relief(const mxf_look *l, const void *vals, int w, int h, uint8_t *rgba) {
    char colours[64];
    snprintf(colours, sizeof colours, "/vsimem/spate_quicklook_%p.txt", (const void *)rgba);
    GDALDataType dt = l->cls ? GDT_Byte : GDT_Float32;
    GDALDatasetH m = ql_mem(w, h, 1, dt, vals, NULL);
    int rc = -1;
    if (m && ql_colour_file(colours, l) == 0 &&
        (l->cls || GDALSetRasterNoDataValue(GDALGetRasterBand(m, 1), NAN) == CE_None)) {
        char *args[] = {"-alpha", l->cls ? "-nearest_color_entry" : NULL, NULL};
        rc = ql_dem(m, "color-relief", colours, args, 4, rgba);
    }
    VSIUnlink(colours);
    if (m) GDALClose(m);
    return rc;
}

/* ---- the map ---- */

/* Grey of the hillshade under the map: gdaldem's 1..255 mapped to 150..235, so that the field's
 * colours stay readable over it. */
static uint8_t ql_grey(uint8_t h) { return (uint8_t)(150 + (85 * (h - 1) + 127) / 254); }

/* The colour rgba (its alpha times QL_OPACITY) over the background bg, into out. */
static void ql_over(const uint8_t rgba[4], const uint8_t bg[3], uint8_t out[3]) {
    double a = QL_OPACITY * rgba[3] / 255.0;
    for (int i = 0; i < 3; i++) out[i] = (uint8_t)lround(a * rgba[i] + (1 - a) * bg[i]);
}

/* The field's values where l's mask is set, NaN elsewhere (malloc'ed; NULL when out of memory). */
static float *ql_masked(const mxf_look *l) {
    size_t nc = l->nx * l->ny;
    float *v = malloc(nc * sizeof *v);
    for (size_t i = 0; v && i < nc; i++) v[i] = l->mask[i] ? l->v[i] : NAN;
    return v;
}

/* The map, RGBA per cell: the field's colours over the grey hillshade, which shows alone where
 * nothing is drawn; QL_NOTERRAIN with alpha 0 where there is no terrain. Returns 0, or -1 after
 * log_error naming `path`. */
static int ql_map(const char *path, const mxf_look *l, uint8_t *map) {
    size_t nc = l->nx * l->ny;
    uint8_t *shade = malloc(nc), *col = malloc(4 * nc);
    float *masked = l->cls ? NULL : ql_masked(l);
    const void *vals = l->cls ? (const void *)l->cls : masked;
    int rc = -1;
    if (!shade || !col || !vals) {
        log_error("%s: out of memory for the quicklook", path);
    } else if (ql_shade(l, shade) < 0 || ql_relief(l, vals, (int)l->nx, (int)l->ny, col) < 0) {
        log_error("%s: GDAL's DEM processing failed: %s", path, CPLGetLastErrorMsg());
    } else {
        for (size_t i = 0; i < nc; i++) {
            int land = isfinite(l->terrain[i]);
            uint8_t g = ql_grey(shade[i]), bg[3] = {g, g, g};
            if (land) ql_over(col + 4 * i, bg, map + 4 * i);
            else memcpy(map + 4 * i, QL_NOTERRAIN, 3);
            map[4 * i + 3] = land ? 255 : 0;
        }
        rc = 0;
    }
    free(shade);
    free(col);
    free(masked);
    return rc;
}

/* ---- files ---- */

/* Writes w x h pixels of nb (3 or 4) interleaved Byte bands as RGB(A) PNG at `path` through
 * GDAL; with gt (and the CRS crs when not empty) GDAL adds <path>.aux.xml holding both, without
 * gt no side-car. Returns
 * 0, or -1 after log_error naming the file. */
static int ql_png(const char *path, int w, int h, int nb, const uint8_t *px, const double *gt,
                  const char *crs) {
    GDALDriverH png = GDALGetDriverByName("PNG");
    if (!png) {
        log_error("%s: GDAL has no PNG driver", path);
        return -1;
    }
    CPLErrorReset();
    GDALDatasetH m = ql_mem(w, h, nb, GDT_Byte, px, gt);
    if (!m || (crs && crs[0] && GDALSetProjection(m, crs) != CE_None)) {
        log_error("%s: cannot make the %d x %d image: %s", path, w, h, CPLGetLastErrorMsg());
        if (m) GDALClose(m);
        return -1;
    }
    for (int b = 0; b < nb; b++)
        GDALSetRasterColorInterpretation(GDALGetRasterBand(m, b + 1),
                                         b < 3 ? GCI_RedBand + b : GCI_AlphaBand);
    /* the map's side-car is its CRS: PAM on for it, whatever the caller set (spate-maxfields
     * turns side-cars off for its rasters) */
    const char *pam = CPLGetThreadLocalConfigOption("GDAL_PAM_ENABLED", NULL);
    char *pam_keep = pam ? CPLStrdup(pam) : NULL;
    CPLSetThreadLocalConfigOption("GDAL_PAM_ENABLED", gt ? "YES" : "NO");
    GDALDatasetH o = GDALCreateCopy(png, path, m, FALSE, NULL, NULL, NULL);
    if (o) GDALClose(o);
    CPLSetThreadLocalConfigOption("GDAL_PAM_ENABLED", pam_keep);
    CPLFree(pam_keep);
    GDALClose(m);
    if (!o || CPLGetLastErrorType() == CE_Failure) {
        log_error("%s: cannot write PNG: %s", path, CPLGetLastErrorMsg());
        return -1;
    }
    return 0;
}

/* The world file of geotransform gt at exactly `path` (GDAL names it by the path's own
 * extension). Returns 0, or -1 after log_error naming the file. */
static int ql_world(const char *path, const double *gt) {
    CPLErrorReset();
    if (!GDALWriteWorldFile(path, CPLGetExtension(path), (double *)gt)) {
        log_error("%s: cannot write the world file: %s", path, CPLGetLastErrorMsg());
        return -1;
    }
    return 0;
}

/* ---- the framed quicklook, drawn with cairo ---- */

static void ql_font(cairo_t *cr, double px) {
    cairo_select_font_face(cr, QL_FONT, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, px);
}

static double ql_text_w(cairo_t *cr, const char *s, double px) {
    cairo_text_extents_t e;
    ql_font(cr, px);
    cairo_text_extents(cr, s, &e);
    return e.x_advance;
}

/* Draws s in black with the top of its capitals at y. */
static void ql_text(cairo_t *cr, double x, double y, const char *s, double px) {
    ql_font(cr, px);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, x, y + 0.73 * px); /* DejaVu Sans: capital height 0.73 em */
    cairo_show_text(cr, s);
}

static void ql_fill(cairo_t *cr, double x, double y, double w, double h, const uint8_t rgb[3]) {
    cairo_set_source_rgb(cr, rgb[0] / 255.0, rgb[1] / 255.0, rgb[2] / 255.0);
    cairo_rectangle(cr, x, y, w, h);
    cairo_fill(cr);
}

/* A 1 px black outline just inside the w x h box at (x, y). */
static void ql_frame(cairo_t *cr, double x, double y, double w, double h) {
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 1);
    cairo_rectangle(cr, x + 0.5, y + 0.5, w - 1, h - 1);
    cairo_stroke(cr);
}

/* Map pixels per cell: the largest whole factor that fits the box, or a fraction for big grids. */
static double ql_scale(size_t nx, size_t ny) {
    double s = fmin((double)QL_MAP_W / (double)nx, (double)QL_MAP_H / (double)ny);
    return s >= 1 ? floor(s) : s;
}

/* The map resampled by GDAL to mw x mh px (nearest cell when enlarged, the average of the cells
 * when reduced) and painted with its top-left corner at (x, y), framed. Returns 0, or -1 after
 * log_error naming `path`. */
static int ql_draw_map(cairo_t *cr, const char *path, const mxf_look *l, const uint8_t *map,
                       int x, int y, int mw, int mh) {
    GDALDatasetH m = ql_mem((int)l->nx, (int)l->ny, 4, GDT_Byte, map, NULL);
    cairo_surface_t *s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, mw, mh);
    uint8_t *rgb = malloc((size_t)mw * (size_t)mh * 3);
    GDALRasterIOExtraArg ea;
    INIT_RASTERIO_EXTRA_ARG(ea);
    ea.eResampleAlg = (size_t)mw >= l->nx ? GRIORA_NearestNeighbour : GRIORA_Average;
    int rc = -1;
    if (!m || !rgb || cairo_surface_status(s) != CAIRO_STATUS_SUCCESS ||
        GDALDatasetRasterIOEx(m, GF_Read, 0, 0, (int)l->nx, (int)l->ny, rgb, mw, mh, GDT_Byte, 3,
                              NULL, 3, 3 * (GSpacing)mw, 1, &ea) != CE_None) {
        log_error("%s: cannot scale the map to %d x %d px: %s", path, mw, mh, CPLGetLastErrorMsg());
    } else {
        cairo_surface_flush(s);
        uint8_t *row = cairo_image_surface_get_data(s);
        int stride = cairo_image_surface_get_stride(s);
        for (int r = 0; r < mh; r++, row += stride)
            for (int c = 0; c < mw; c++) {
                const uint8_t *p = rgb + 3 * ((size_t)r * (size_t)mw + (size_t)c);
                ((uint32_t *)row)[c] = 0xff000000u | (uint32_t)p[0] << 16 | (uint32_t)p[1] << 8 | p[2];
            }
        cairo_surface_mark_dirty(s);
        cairo_set_source_surface(cr, s, x, y);
        cairo_paint(cr);
        ql_frame(cr, x - 1, y - 1, mw + 2, mh + 2);
        rc = 0;
    }
    if (m) GDALClose(m);
    cairo_surface_destroy(s);
    free(rgb);
    return rc;
}

/* Scale bar under the map: a round length near a quarter of the map's width. */
static void ql_draw_scalebar(cairo_t *cr, const mxf_look *l, int x0, int y0, int mw, double sc) {
    double cell = l->gt[1], width_m = (double)l->nx * cell, target = width_m / 4;
    if (!(target > 0)) return;
    double p = pow(10, floor(log10(target))), len = p;
    if (5 * p <= target) len = 5 * p;
    else if (2 * p <= target) len = 2 * p;
    int px = (int)lround(len / cell * sc);
    if (px < 2 || px > mw) return;
    const uint8_t black[3] = {0, 0, 0};
    ql_fill(cr, x0, y0 + 8, px, 4, black);
    ql_fill(cr, x0, y0 + 2, 2, 14, black);
    ql_fill(cr, x0 + px - 2, y0 + 2, 2, 14, black);
    char lab[48];
    if (len >= 1000) snprintf(lab, sizeof lab, "%g km", len / 1000);
    else snprintf(lab, sizeof lab, "%g m", len);
    ql_text(cr, x0 + px + 8, y0 + 3, lab, QL_LABEL_PX);
    const char *north = "north up";
    ql_text(cr, x0 + mw - ql_text_w(cr, north, QL_LABEL_PX), y0 + 3, north, QL_LABEL_PX);
}

/* A colour swatch (framed 24 x 16 px) with its label to the right. */
static void ql_swatch(cairo_t *cr, int x, int y, const uint8_t rgb[3], const char *label) {
    ql_fill(cr, x, y, 24, 16, rgb);
    ql_frame(cr, x, y, 24, 16);
    ql_text(cr, x + 32, y + 2, label, QL_LABEL_PX);
}

static void ql_fmt(char *buf, size_t cap, double v) {
    snprintf(buf, cap, "%.3g", fabs(v) < 5e-13 ? 0.0 : v);
}

/* Vertical colour bar of h px with the unit above it, max at the top and min at the bottom, in
 * the map's colours over flat wet ground. Returns the y under it, or -1 after a CPLError. */
static int ql_draw_colourbar(cairo_t *cr, const mxf_look *l, int x, int y, int h) {
    char lab[64];
    snprintf(lab, sizeof lab, "(%s)", l->unit && l->unit[0] ? l->unit : "-");
    ql_text(cr, x, y, lab, QL_LABEL_PX);
    y += 24;
    float *v = malloc((size_t)h * sizeof *v);
    uint8_t *rgba = malloc((size_t)h * 4);
    int rc = -1;
    for (int k = 0; v && k < h; k++) v[k] = (float)(l->vmax - (l->vmax - l->vmin) * k / (h - 1));
    if (v && rgba && ql_relief(l, v, 1, h, rgba) == 0) {
        for (int k = 0; k < h; k++) {
            uint8_t rgb[3];
            ql_over(rgba + 4 * k, QL_DRY, rgb);
            ql_fill(cr, x, y + k, 28, 1, rgb);
        }
        rc = 0;
    }
    free(v);
    free(rgba);
    if (rc < 0) return -1;
    ql_frame(cr, x, y, 28, h);
    const double at[3] = {1, 0.5, 0};
    const uint8_t black[3] = {0, 0, 0};
    for (int k = 0; k < 3; k++) {
        int ty = y + (int)lround((1 - at[k]) * (h - 1));
        ql_fill(cr, x + 28, ty, 6, 1, black);
        char val[32];
        ql_fmt(val, sizeof val, l->vmin + at[k] * (l->vmax - l->vmin));
        snprintf(lab, sizeof lab, "%s%s", k == 0 ? "max " : k == 2 ? "min " : "", val);
        ql_text(cr, x + 40, ty - 5, lab, QL_LABEL_PX);
    }
    return y + h + 20;
}

/* The legend at (x, y): the classes (over flat ground, as on the map) or the colour bar, then
 * the dry and no-terrain swatches. Returns 0, or -1 after a CPLError. */
static int ql_draw_legend(cairo_t *cr, const mxf_look *l, int x, int y, int mh) {
    if (l->cls) {
        for (int k = l->nclass - 1; k >= 1; k--, y += 26) {
            uint8_t rgb[3], rgba[4] = {l->class_rgb[k][0], l->class_rgb[k][1], l->class_rgb[k][2], 255};
            ql_over(rgba, QL_DRY, rgb);
            ql_swatch(cr, x, y, rgb, l->class_names[k]);
        }
        ql_swatch(cr, x, y, QL_DRY, l->class_names[0]);
    } else {
        int h = mh - 120;
        if (h > 300) h = 300;
        if (h < 60) h = 60;
        y = ql_draw_colourbar(cr, l, x, y, h);
        if (y < 0) return -1;
        ql_swatch(cr, x, y, QL_DRY, "dry");
    }
    ql_swatch(cr, x, y + 26, QL_NOTERRAIN, "no terrain");
    return 0;
}

/* Size of the framed picture and of its map (mw x mh px at sc px per cell). */
typedef struct {
    int w, h, mw, mh, legend_w;
    double sc;
} ql_layout;

static ql_layout ql_measure(cairo_t *cr, const mxf_look *l) {
    ql_layout o = {.sc = ql_scale(l->nx, l->ny), .legend_w = QL_LEGEND_W};
    o.mw = (int)lround((double)l->nx * o.sc);
    o.mh = (int)lround((double)l->ny * o.sc);
    if (o.mw < 1) o.mw = 1;
    if (o.mh < 1) o.mh = 1;
    int legend_h = l->cls ? 26 * (l->nclass + 2) + 20 : 420;
    for (int k = 0; l->cls && k < l->nclass; k++) {
        int w = 48 + (int)ceil(ql_text_w(cr, l->class_names[k], QL_LABEL_PX));
        if (w > o.legend_w) o.legend_w = w;
    }
    o.w = QL_PAD + o.mw + QL_PAD + o.legend_w;
    o.h = QL_TITLE_H + (o.mh > legend_h ? o.mh : legend_h) + QL_BOTTOM_H;
    int tw = (int)ceil(ql_text_w(cr, l->title, QL_TITLE_PX)) + 2 * QL_PAD;
    if (o.w < tw) o.w = tw;
    return o;
}

/* The framed quicklook of `map` as RGB pixels (malloc'ed into *rgb, *w x *h). Returns 0, or -1
 * after log_error naming `path`. */
static int ql_frame_picture(const char *path, const mxf_look *l, const uint8_t *map, uint8_t **rgb,
                            int *w, int *h) {
    cairo_surface_t *probe = cairo_image_surface_create(CAIRO_FORMAT_RGB24, 1, 1);
    cairo_t *pc = cairo_create(probe);
    ql_layout o = ql_measure(pc, l);
    cairo_destroy(pc);
    cairo_surface_destroy(probe);
    cairo_surface_t *s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, o.w, o.h);
    cairo_t *cr = cairo_create(s);
    ql_fill(cr, 0, 0, o.w, o.h, QL_WHITE);
    ql_text(cr, QL_PAD, 12, l->title, QL_TITLE_PX);
    int rc = ql_draw_map(cr, path, l, map, QL_PAD, QL_TITLE_H, o.mw, o.mh);
    if (rc == 0) {
        ql_draw_scalebar(cr, l, QL_PAD, QL_TITLE_H + o.mh + 10, o.mw, o.sc);
        rc = ql_draw_legend(cr, l, QL_PAD + o.mw + QL_PAD + 8, QL_TITLE_H, o.mh);
        if (rc < 0) log_error("%s: GDAL's colour relief failed: %s", path, CPLGetLastErrorMsg());
    }
    cairo_surface_flush(s);
    *rgb = rc == 0 ? malloc((size_t)o.w * (size_t)o.h * 3) : NULL;
    if (rc == 0 && (cairo_status(cr) != CAIRO_STATUS_SUCCESS || !*rgb)) {
        log_error("%s: cannot draw the quicklook: %s", path,
                  *rgb ? cairo_status_to_string(cairo_status(cr)) : "out of memory");
        rc = -1;
    }
    for (int r = 0; rc == 0 && r < o.h; r++) {
        const uint32_t *row = (const uint32_t *)(cairo_image_surface_get_data(s) +
                                                 (size_t)r * (size_t)cairo_image_surface_get_stride(s));
        for (int c = 0; c < o.w; c++) {
            uint8_t *p = *rgb + 3 * ((size_t)r * (size_t)o.w + (size_t)c);
            p[0] = (uint8_t)(row[c] >> 16);
            p[1] = (uint8_t)(row[c] >> 8);
            p[2] = (uint8_t)row[c];
        }
    }
    cairo_destroy(cr);
    cairo_surface_destroy(s);
    *w = o.w;
    *h = o.h;
    return rc;
}

int mxf_look_write(const char *png, const char *map_png, const char *map_world, const mxf_look *l) {
    mxf_look w = *l;
    if (!(w.vmax > w.vmin)) { /* one value: a unit-wide scale around it */
        double a = fabs(w.vmin) > 0 ? 0.5 * fabs(w.vmin) : 0.5;
        w.vmin -= a;
        w.vmax += a;
        if (l->vmin >= 0 && w.vmin < 0) w.vmin = 0;
    }
    uint8_t *map = malloc(l->nx * l->ny * 4), *pic = NULL;
    int pw = 0, ph = 0, rc = -1;
    if (!map) log_error("%s: out of memory for the quicklook", map_png);
    else if (ql_map(map_png, &w, map) == 0 &&
             ql_png(map_png, (int)l->nx, (int)l->ny, 4, map, l->gt, l->crs_wkt) == 0 &&
             ql_world(map_world, l->gt) == 0 && ql_frame_picture(png, &w, map, &pic, &pw, &ph) == 0)
        rc = ql_png(png, pw, ph, 3, pic, NULL, NULL);
    free(map);
    free(pic);
    return rc;
}
