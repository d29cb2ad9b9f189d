/* qml: QGIS style and project XML on GDAL's CPLXMLNode (see qml.h). */
#include "qml.h"

#include <cpl_conv.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ColorBrewer 5-class schemes (Cynthia Brewer, colorbrewer2.org); Blues is the lighter half of
 * the 9-class scheme's dark end (222,235,247 .. 8,48,107), as the maxfields quicklooks use. */
const qml_ramp qml_blues = {
    "Blues", {{222, 235, 247}, {158, 202, 225}, {66, 146, 198}, {8, 81, 156}, {8, 48, 107}}};
const qml_ramp qml_pubu = {
    "PuBu", {{241, 238, 246}, {189, 201, 225}, {116, 169, 207}, {43, 140, 190}, {4, 90, 141}}};
const qml_ramp qml_gnbu = {
    "GnBu", {{240, 249, 232}, {186, 228, 188}, {123, 204, 196}, {67, 162, 202}, {8, 104, 172}}};
const qml_ramp qml_purples = {
    "Purples", {{242, 240, 247}, {203, 201, 226}, {158, 154, 200}, {117, 107, 177}, {84, 39, 143}}};
const qml_ramp qml_ylorrd = {
    "YlOrRd", {{255, 255, 178}, {254, 204, 92}, {253, 141, 60}, {240, 59, 32}, {189, 0, 38}}};
const qml_ramp qml_orrd = {
    "OrRd", {{254, 240, 217}, {253, 204, 138}, {252, 141, 89}, {227, 74, 51}, {179, 0, 0}}};
const qml_ramp qml_rdylbu = {
    "RdYlBu", {{215, 25, 28}, {253, 174, 97}, {255, 255, 191}, {171, 217, 233}, {44, 123, 182}}};

void qml_ramp_at(const qml_ramp *r, double t, uint8_t rgb[3]) {
    t = isfinite(t) ? fmin(fmax(t, 0), 1) : 0;
    double x = t * 4;
    int k = x >= 4 ? 3 : (int)x;
    double f = x - k;
    for (int c = 0; c < 3; c++)
        rgb[c] = (uint8_t)lround(r->rgb[k][c] + f * (r->rgb[k + 1][c] - r->rgb[k][c]));
}

CPLXMLNode *qml_node(CPLXMLNode *parent, const char *name) {
    return CPLCreateXMLNode(parent, CXT_Element, name);
}

CPLXMLNode *qml_set(CPLXMLNode *n, const char *name, const char *fmt, ...) {
    char v[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(v, sizeof v, fmt, ap);
    va_end(ap);
    CPLAddXMLAttributeAndValue(n, name, v);
    return n;
}

CPLXMLNode *qml_text(CPLXMLNode *parent, const char *name, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    int len = vsnprintf(NULL, 0, fmt, ap); /* a long text (a CRS's WKT) fits whole */
    va_end(ap);
    char *v = malloc((size_t)(len > 0 ? len : 0) + 1);
    if (!v) return NULL;
    va_start(ap, fmt);
    vsnprintf(v, (size_t)len + 1, fmt, ap);
    va_end(ap);
    CPLXMLNode *n = CPLCreateXMLElementAndValue(parent, name, v);
    free(v);
    return n;
}

void qml_option(CPLXMLNode *parent, const char *name, const char *value, const char *type) {
    CPLXMLNode *o = qml_node(parent, "Option");
    CPLAddXMLAttributeAndValue(o, "name", name);
    CPLAddXMLAttributeAndValue(o, "value", value);
    CPLAddXMLAttributeAndValue(o, "type", type);
}

CPLXMLNode *qml_style(void) {
    CPLXMLNode *q = qml_node(NULL, "qgis");
    CPLAddXMLAttributeAndValue(q, "version", QML_QGIS_VERSION);
    CPLAddXMLAttributeAndValue(q, "styleCategories", "AllStyleCategories");
    return q;
}

char *qml_document(const CPLXMLNode *root) {
    static const char doctype[] = "<!DOCTYPE qgis PUBLIC 'http://mrcc.com/qgis.dtd' 'SYSTEM'>\n";
    char *xml = CPLSerializeXMLTree(root);
    if (!xml) return NULL;
    size_t n = strlen(doctype) + strlen(xml) + 1;
    char *doc = malloc(n);
    if (doc) snprintf(doc, n, "%s%s", doctype, xml);
    CPLFree(xml);
    return doc;
}

int qml_embed(CPLXMLNode *dest, const CPLXMLNode *style) {
    if (!style || style->eType != CXT_Element || strcmp(style->pszValue, "qgis") != 0) return -1;
    /* CPLCloneXMLTree copies a node with its following siblings: the whole child list at once,
     * then each element is unlinked from it and appended to dest, the rest freed */
    CPLXMLNode *c = CPLCloneXMLTree(style->psChild);
    while (c) {
        CPLXMLNode *next = c->psNext;
        c->psNext = NULL;
        if (c->eType == CXT_Element) CPLAddXMLChild(dest, c);
        else CPLDestroyXMLNode(c);
        c = next;
    }
    return 0;
}
