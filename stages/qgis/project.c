/* project: the QGIS project document over the maps and the damage layers (see qgis.h). The
 * elements are those of a project QGIS 3.22 writes (QgsProject::writeProjectFile): the project's
 * CRS, the layer tree, one <maplayer> per layer with its source, CRS and style, relative paths,
 * and the view's extent; QGIS gives the rest its defaults. */
#include <ctype.h>
#include <stdio.h>
#include <string.h>

#include "qgis.h"

#define QGS_FLOOD_GROUP "flood maps"
#define QGS_DAMAGE_GROUP "damage"
#define QGS_FIRST_MAP "max_depth" /* the flood map shown when the project opens */

void qgs_srs(CPLXMLNode *parent, const char *wkt, const char *authid) {
    CPLXMLNode *s = qml_node(parent, "spatialrefsys");
    qml_text(s, "wkt", "%s", wkt ? wkt : "");
    if (authid && authid[0]) qml_text(s, "authid", "%s", authid);
}

/* A layer id QGIS accepts and a reader recognises: "spate_" + the name, other characters than
 * letters, digits and '_' replaced by '_'. */
static void qgs_layer_id(char *buf, size_t cap, const char *prefix, const char *name) {
    int n = snprintf(buf, cap, "spate_%s%s", prefix, name);
    for (char *p = buf; n > 0 && *p; p++)
        if (!isalnum((unsigned char)*p) && *p != '_') *p = '_';
}

/* <extent> of e (xmin, ymin, xmax, ymax) appended to parent. */
static void qgs_extent(CPLXMLNode *parent, const double e[4]) {
    CPLXMLNode *x = qml_node(parent, "extent");
    qml_text(x, "xmin", "%.17g", e[0]);
    qml_text(x, "ymin", "%.17g", e[1]);
    qml_text(x, "xmax", "%.17g", e[2]);
    qml_text(x, "ymax", "%.17g", e[3]);
}

/* A layer-tree group `name` appended to parent, shown and expanded. */
static CPLXMLNode *qgs_tree_group(CPLXMLNode *parent, const char *name) {
    CPLXMLNode *g = qml_node(parent, "layer-tree-group");
    qml_set(g, "name", "%s", name);
    qml_set(g, "checked", "Qt::Checked");
    qml_set(g, "expanded", "1");
    return g;
}

/* A layer of the layer tree (the <maplayer> of the same id holds the rest), shown or not. */
static void qgs_tree_layer(CPLXMLNode *group, const char *id, const char *name,
                           const char *source, const char *provider, int shown) {
    CPLXMLNode *l = qml_node(group, "layer-tree-layer");
    qml_set(l, "id", "%s", id);
    qml_set(l, "name", "%s", name);
    qml_set(l, "source", "%s", source);
    qml_set(l, "providerKey", "%s", provider);
    qml_set(l, "checked", shown ? "Qt::Checked" : "Qt::Unchecked");
    qml_set(l, "expanded", "1");
}

/* A <maplayer> with what every layer has; the caller adds its provider and style. */
static CPLXMLNode *qgs_maplayer(CPLXMLNode *layers, const char *type, const char *id,
                                const char *name, const char *source, const char *wkt,
                                const char *authid, const double ext[4]) {
    CPLXMLNode *m = qml_node(layers, "maplayer");
    qml_set(m, "type", "%s", type);
    qgs_extent(m, ext);
    qml_text(m, "id", "%s", id);
    qml_text(m, "datasource", "%s", source);
    qml_text(m, "layername", "%s", name);
    qgs_srs(qml_node(m, "srs"), wkt, authid);
    return m;
}

/* QGIS's name of the geometry kind of an OGR geometry type name (Polygon, MultiLineString ...):
 * Point, Line or Polygon; "" when neither. */
static const char *qgs_geometry_kind(const char *ogr_name) {
    if (strstr(ogr_name, "Polygon") || strstr(ogr_name, "Surface")) return "Polygon";
    if (strstr(ogr_name, "Line") || strstr(ogr_name, "Curve")) return "Line";
    if (strstr(ogr_name, "Point")) return "Point";
    return "";
}

/* The flood maps' group: every map but the terrain, one shown at a time (QGIS's mutually
 * exclusive group), max_depth (else the first) shown. */
static void qgs_flood_group(CPLXMLNode *root, const qgs_project_in *p) {
    CPLXMLNode *g = qgs_tree_group(root, QGS_FLOOD_GROUP);
    int shown = 0, k = 0;
    for (size_t i = 0; i < p->nr; i++)
        if (p->r[i].look->render != QGS_HILLSHADE) {
            if (strcmp(p->r[i].stem, QGS_FIRST_MAP) == 0) shown = k;
            k++;
        }
    qml_set(g, "mutually-exclusive", "1");
    qml_set(g, "mutually-exclusive-child", "%d", shown);
    k = 0;
    for (size_t i = 0; i < p->nr; i++) {
        const qgs_raster *r = &p->r[i];
        if (r->look->render == QGS_HILLSHADE) continue;
        char id[160], name[160];
        qgs_layer_id(id, sizeof id, "", r->stem);
        qgs_layer_name(r, name, sizeof name);
        qgs_tree_layer(g, id, name, r->source, "gdal", k++ == shown);
    }
}

/* The layer tree, top to bottom: the damage group, the flood maps' group, the hillshade. */
static void qgs_layer_tree(CPLXMLNode *q, const qgs_project_in *p) {
    CPLXMLNode *root = qml_node(q, "layer-tree-group");
    if (p->nv) {
        CPLXMLNode *g = qgs_tree_group(root, QGS_DAMAGE_GROUP);
        for (size_t i = 0; i < p->nv; i++) {
            char id[200];
            qgs_layer_id(id, sizeof id, "damage_", p->v[i].name);
            qgs_tree_layer(g, id, p->v[i].name, p->v[i].source, "ogr", 1);
        }
    }
    qgs_flood_group(root, p);
    for (size_t i = 0; i < p->nr; i++) {
        const qgs_raster *r = &p->r[i];
        if (r->look->render != QGS_HILLSHADE) continue;
        char id[160], name[160];
        qgs_layer_id(id, sizeof id, "", r->stem);
        qgs_layer_name(r, name, sizeof name);
        qgs_tree_layer(root, id, name, r->source, "gdal", 1);
    }
}

/* <projectlayers>: every layer with its source, CRS, provider and a copy of its style. */
static void qgs_layers(CPLXMLNode *q, const qgs_project_in *p) {
    CPLXMLNode *layers = qml_node(q, "projectlayers");
    for (size_t i = 0; i < p->nv; i++) {
        const qgs_vector *v = &p->v[i];
        char id[200];
        qgs_layer_id(id, sizeof id, "damage_", v->name);
        CPLXMLNode *m = qgs_maplayer(layers, "vector", id, v->name, v->source, v->wkt, v->authid,
                                     v->extent);
        qml_set(m, "geometry", "%s", qgs_geometry_kind(v->geom));
        qml_set(m, "wkbType", "%s", v->geom);
        qml_set(qml_text(m, "provider", "ogr"), "encoding", "UTF-8");
        if (v->root) qml_embed(m, v->root);
    }
    for (size_t i = 0; i < p->nr; i++) {
        const qgs_raster *r = &p->r[i];
        char id[160], name[160];
        qgs_layer_id(id, sizeof id, "", r->stem);
        qgs_layer_name(r, name, sizeof name);
        CPLXMLNode *m = qgs_maplayer(layers, "raster", id, name, r->source, r->wkt, r->authid,
                                     r->extent);
        qml_text(m, "provider", "gdal");
        qml_embed(m, p->styles[i]);
    }
}

/* The view: the first map's extent, in the map canvas (QGIS desktop) and as the project's
 * default view (QgsProjectViewSettings). */
static void qgs_view(CPLXMLNode *q, const qgs_raster *first) {
    CPLXMLNode *c = qml_node(q, "mapcanvas");
    qml_set(c, "name", "theMapCanvas");
    qgs_extent(c, first->extent);
    qml_text(c, "rotation", "0");
    qgs_srs(qml_node(c, "destinationsrs"), first->wkt, first->authid);
    CPLXMLNode *vs = qml_node(q, "ProjectViewSettings");
    qml_set(vs, "UseProjectScales", "0");
    qml_set(vs, "rotation", "0");
    CPLXMLNode *d = qml_node(vs, "DefaultViewExtent");
    static const char *const k[4] = {"xmin", "ymin", "xmax", "ymax"};
    for (int j = 0; j < 4; j++) qml_set(d, k[j], "%.17g", first->extent[j]);
    qgs_srs(d, first->wkt, first->authid);
}

CPLXMLNode *qgs_project(const qgs_project_in *p) {
    if (p->nr == 0) return NULL;
    CPLXMLNode *q = qml_node(NULL, "qgis");
    if (!q) return NULL;
    qml_set(q, "version", QML_QGIS_VERSION);
    qml_set(q, "projectname", "%s", p->title);
    qml_text(q, "title", "%s", p->title);
    const qgs_raster *first = &p->r[0];
    qgs_srs(qml_node(q, "projectCrs"), first->wkt, first->authid);
    qgs_layer_tree(q, p);
    qgs_layers(q, p);
    CPLXMLNode *props = qml_node(q, "properties");
    qml_set(qml_text(qml_node(props, "Paths"), "Absolute", "false"), "type", "bool");
    qgs_view(q, first);
    return q;
}
