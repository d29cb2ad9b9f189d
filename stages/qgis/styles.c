/* styles: the QGIS styles of the map rasters (see qgis.h). The renderers and their attributes
 * are those QGIS 3.22 writes for its hillshade, single-band pseudocolour and paletted
 * renderers; QGIS fills in what is left out with its defaults. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "qgis.h"

#define QGS_OPACITY 0.8   /* flood maps over the hillshade: the relief shows through */
#define QGS_RAMP_ITEMS 5  /* the ramp's classes, evenly spaced over its range */

void qgs_layer_name(const qgs_raster *r, char *buf, size_t cap) {
    if (r->look->render == QGS_HILLSHADE) snprintf(buf, cap, "%s (hillshade)", r->stem);
    else if (r->unit[0]) snprintf(buf, cap, "%s (%s)", r->stem, r->unit);
    else snprintf(buf, cap, "%s", r->stem);
}

/* The range a ramp spans: [0 or min, max], widened to a span of 1 when it is empty (a map
 * with one value or none), so that QGIS gets increasing items. */
static void qgs_ramp_range(const qgs_raster *r, double *lo, double *hi) {
    *lo = r->look->from_zero ? fmin(0, r->min) : r->min;
    *hi = r->max;
    if (!(*hi > *lo)) *hi = *lo + 1;
}

/* <minMaxOrigin> with limits None: QGIS keeps the stored range instead of its own stretch. */
static void qgs_minmax_origin(CPLXMLNode *rr) {
    CPLXMLNode *m = qml_node(rr, "minMaxOrigin");
    qml_text(m, "limits", "None");
    qml_text(m, "extent", "WholeRaster");
    qml_text(m, "statAccuracy", "Exact");
}

/* The legend of a ramp (QGIS's continuous legend): its ends with 3 decimals at most and the
 * map's unit. */
static void qgs_ramp_legend(CPLXMLNode *sh, const char *unit) {
    CPLXMLNode *l = qml_node(sh, "rampLegendSettings");
    qml_set(l, "useContinuousLegend", "1");
    qml_set(l, "prefix", "%s", "");
    qml_set(l, "suffix", "%s%s", unit[0] ? " " : "", unit);
    CPLXMLNode *f = qml_set(qml_node(l, "numericFormat"), "id", "basic");
    CPLXMLNode *o = qml_set(qml_node(f, "Option"), "type", "Map");
    qml_option(o, "decimals", "3", "int");
    qml_option(o, "show_trailing_zeros", "false", "bool");
    qml_option(o, "show_thousand_separator", "false", "bool");
}

/* The ramp of a QGS_RAMP map: QGS_RAMP_ITEMS colours of its ramp, interpolated between them. */
static void qgs_ramp_shader(CPLXMLNode *rr, const qgs_raster *r) {
    double lo, hi;
    qgs_ramp_range(r, &lo, &hi);
    qml_set(rr, "classificationMin", "%.9g", lo);
    qml_set(rr, "classificationMax", "%.9g", hi);
    qgs_minmax_origin(rr);
    CPLXMLNode *sh = qml_node(qml_node(rr, "rastershader"), "colorrampshader");
    qml_set(sh, "colorRampType", "INTERPOLATED");
    qml_set(sh, "classificationMode", "1"); /* continuous */
    qml_set(sh, "clip", "0");
    qml_set(sh, "minimumValue", "%.9g", lo);
    qml_set(sh, "maximumValue", "%.9g", hi);
    for (int k = 0; k < QGS_RAMP_ITEMS; k++) {
        double t = (double)k / (QGS_RAMP_ITEMS - 1), v = lo + t * (hi - lo);
        uint8_t c[3];
        qml_ramp_at(r->look->ramp, t, c);
        CPLXMLNode *it = qml_node(sh, "item");
        qml_set(it, "value", "%.9g", v);
        qml_set(it, "color", "#%02x%02x%02x", c[0], c[1], c[2]);
        qml_set(it, "alpha", "255");
        qml_set(it, "label", "%.3g%s%s", v, r->unit[0] ? " " : "", r->unit);
    }
    qgs_ramp_legend(sh, r->unit);
}

/* The classes of a QGS_PALETTE map, with the colours and names its file holds. */
static void qgs_palette(CPLXMLNode *rr, const qgs_raster *r) {
    qgs_minmax_origin(rr);
    CPLXMLNode *pal = qml_node(rr, "colorPalette");
    for (size_t k = 0; k < r->ncls; k++) {
        const qgs_class *c = &r->cls[k];
        CPLXMLNode *e = qml_node(pal, "paletteEntry");
        qml_set(e, "value", "%d", c->value);
        qml_set(e, "color", "#%02x%02x%02x", c->rgba[0], c->rgba[1], c->rgba[2]);
        qml_set(e, "alpha", "%d", c->rgba[3]);
        qml_set(e, "label", "%s", c->name);
    }
}

/* The terrain resampled bilinearly by GDAL before the renderer (QGIS's "early resampling"):
 * the hillshade of the zoomed-in cells, nearest-neighbour blocks, would show every cell edge. */
static void qgs_early_bilinear(CPLXMLNode *pipe) {
    CPLXMLNode *rs = qml_node(qml_node(pipe, "provider"), "resampling");
    qml_set(rs, "enabled", "true");
    qml_set(rs, "zoomedInResamplingMethod", "bilinear");
    qml_set(rs, "zoomedOutResamplingMethod", "bilinear");
    qml_set(rs, "maxOversampling", "2");
}

/* QGIS's hillshade renderer: light from the north-west, 45 degrees up, heights and cells both in
 * metres (z factor 1). */
static void qgs_hillshade(CPLXMLNode *rr) {
    qml_set(rr, "azimuth", "315");
    qml_set(rr, "angle", "45");
    qml_set(rr, "zfactor", "1");
    qml_set(rr, "multidirection", "0");
    qgs_minmax_origin(rr);
}

/* The value 0 drawn transparent: cells a flood never reached. */
static void qgs_zero_clear(CPLXMLNode *rr) {
    CPLXMLNode *e = qml_node(qml_node(qml_node(rr, "rasterTransparency"), "singleValuePixelList"),
                             "pixelListEntry");
    qml_set(e, "min", "0");
    qml_set(e, "max", "0");
    qml_set(e, "percentTransparent", "100");
}

CPLXMLNode *qgs_raster_style(const qgs_raster *r) {
    static const char *const types[] = {
        [QGS_HILLSHADE] = "hillshade", [QGS_RAMP] = "singlebandpseudocolor",
        [QGS_PALETTE] = "paletted"};
    CPLXMLNode *q = qml_style();
    if (!q) return NULL;
    CPLXMLNode *pipe = qml_node(q, "pipe");
    int early = r->look->render == QGS_HILLSHADE;
    if (early) qgs_early_bilinear(pipe);
    CPLXMLNode *rr = qml_node(pipe, "rasterrenderer");
    qml_set(rr, "type", "%s", types[r->look->render]);
    qml_set(rr, "band", "1");
    qml_set(rr, "alphaBand", "-1");
    qml_set(rr, "opacity", "%g", r->look->render == QGS_HILLSHADE ? 1.0 : QGS_OPACITY);
    qml_set(rr, "nodataColor", "%s", "");
    if (r->look->zero_clear) qgs_zero_clear(rr);
    switch (r->look->render) {
    case QGS_HILLSHADE: qgs_hillshade(rr); break;
    case QGS_RAMP: qgs_ramp_shader(rr, r); break;
    case QGS_PALETTE: qgs_palette(rr, r); break;
    }
    qml_text(pipe, "resamplingStage", early ? "provider" : "resamplingFilter");
    qml_text(q, "blendMode", "0");
    return q;
}
