/* style: the QGIS style of the damage layers of assets.gpkg (see damage.h), a graduated
 * renderer as QGIS 3.22 writes it (QgsGraduatedSymbolRenderer::save): QGIS reads it from the
 * GeoPackage's layer_styles table when the layer is opened, and spate-qgis copies it into its
 * project. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "../../common/qml.h"
#include "damage.h"

#define DMG_NCLASS 4            /* classes of equal width over (0, largest damage] */
#define DMG_NA_VALUE -1         /* what the renderer's expression gives a damage left empty */

/* A graduated class: [lower, upper], its fill colour (r, g, b, alpha) and legend label. */
typedef struct {
    double lower, upper;
    uint8_t rgba[4];
    char label[256];
} dmg_class;

/* A solid fill with an outline, QGIS's SimpleFill symbol layer. */
static void dmg_fill_symbol(CPLXMLNode *symbols, int k, const uint8_t rgba[4], double outline_mm) {
    CPLXMLNode *s = qml_node(symbols, "symbol");
    qml_set(s, "type", "fill");
    qml_set(s, "name", "%d", k);
    qml_set(s, "alpha", "1");
    qml_set(s, "clip_to_extent", "1");
    qml_set(s, "force_rhr", "0");
    CPLXMLNode *l = qml_node(s, "layer");
    qml_set(l, "class", "SimpleFill");
    qml_set(l, "pass", "0");
    qml_set(l, "locked", "0");
    qml_set(l, "enabled", "1");
    CPLXMLNode *o = qml_set(qml_node(l, "Option"), "type", "Map");
    char v[64];
    snprintf(v, sizeof v, "%d,%d,%d,%d", rgba[0], rgba[1], rgba[2], rgba[3]);
    qml_option(o, "color", v, "QString");
    qml_option(o, "outline_color", "35,35,35,255", "QString");
    qml_option(o, "outline_style", "solid", "QString");
    snprintf(v, sizeof v, "%g", outline_mm);
    qml_option(o, "outline_width", v, "QString");
    qml_option(o, "outline_width_unit", "MM", "QString");
    qml_option(o, "style", "solid", "QString");
}

/* The classes of damages d[0..n-1] (NaN = not defined) in currency cur: a grey class for the
 * undefined ones (when there are any), a pale one for no damage, then DMG_NCLASS classes of
 * equal width up to the largest damage, yellow to red. Returns the count written into c. */
static size_t dmg_classes(const double *d, size_t n, const char *cur, dmg_class *c) {
    double top = 0;
    int na = 0;
    for (size_t i = 0; i < n; i++) {
        if (isnan(d[i])) na = 1;
        else if (d[i] > top) top = d[i];
    }
    size_t k = 0;
    if (na) c[k++] = (dmg_class){DMG_NA_VALUE, DMG_NA_VALUE, {150, 150, 150, 200},
                                 "damage not defined (no maximum damage for the class)"};
    c[k++] = (dmg_class){0, 0, {240, 240, 240, 200}, "no damage"};
    for (int j = 0; top > 0 && j < DMG_NCLASS; j++) {
        dmg_class *x = &c[k++];
        x->lower = top * j / DMG_NCLASS;
        x->upper = top * (j + 1) / DMG_NCLASS;
        qml_ramp_at(&qml_ylorrd, (double)j / (DMG_NCLASS - 1), x->rgba);
        x->rgba[3] = 230;
        snprintf(x->label, sizeof x->label, "%.0f - %.0f %s", x->lower, x->upper, cur);
    }
    return k;
}

/* The style of damages d[0..n-1] in currency cur, outlines outline_mm wide: a <qgis> tree. */
static CPLXMLNode *dmg_style(const double *d, size_t n, const char *cur, double outline_mm) {
    dmg_class c[DMG_NCLASS + 2];
    size_t nc = dmg_classes(d, n, cur, c);
    CPLXMLNode *q = qml_style();
    CPLXMLNode *r = qml_node(q, "renderer-v2");
    qml_set(r, "type", "graduatedSymbol");
    qml_set(r, "attr", "coalesce(\"damage\", %d)", DMG_NA_VALUE);
    qml_set(r, "graduatedMethod", "GraduatedColor");
    qml_set(r, "symbollevels", "0");
    qml_set(r, "enableorderby", "0");
    qml_set(r, "forceraster", "0");
    CPLXMLNode *ranges = qml_node(r, "ranges"), *symbols = qml_node(r, "symbols");
    for (size_t k = 0; k < nc; k++) {
        CPLXMLNode *x = qml_node(ranges, "range");
        qml_set(x, "lower", "%.17g", c[k].lower);
        qml_set(x, "upper", "%.17g", c[k].upper);
        qml_set(x, "symbol", "%zu", k);
        qml_set(x, "label", "%s", c[k].label);
        qml_set(x, "render", "true");
        dmg_fill_symbol(symbols, (int)k, c[k].rgba, outline_mm);
    }
    qml_set(qml_node(r, "classificationMethod"), "id", "EqualInterval");
    qml_text(q, "blendMode", "0");
    qml_text(q, "featureBlendMode", "0");
    qml_text(q, "layerOpacity", "1");
    qml_text(q, "layerGeometryType", "2"); /* polygons */
    return q;
}

char *dmg_style_qml(const dmg_study *st, int subs) {
    size_t n = subs ? st->subs.n : st->blds.n;
    double *d = malloc((n ? n : 1) * sizeof *d);
    if (!d) return NULL;
    for (size_t i = 0; i < n; i++) d[i] = subs ? st->sub[i].r.damage : st->bld[i].damage;
    char cur[160];
    if (subs) snprintf(cur, sizeof cur, "%s", st->sub_currency);
    else snprintf(cur, sizeof cur, "%s %s", st->curves.currency, st->curves.price_year);
    CPLXMLNode *q = dmg_style(d, n, cur, subs ? 0.6 : 0.3);
    free(d);
    char *doc = q ? qml_document(q) : NULL;
    if (q) CPLDestroyXMLNode(q);
    return doc;
}
