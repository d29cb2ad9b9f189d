/* qml: the XML of QGIS styles (.qml) and projects (.qgs), built as GDAL's CPLXMLNode trees
 * (cpl_minixml.h), so that escaping and serialisation are GDAL's, and the colour ramps they use.
 *
 * A style is a <qgis> element whose children are what QGIS 3.22 keeps of a layer's look (the
 * raster <pipe>, a vector <renderer-v2>, <blendMode>, ...): the same children go into a .qml
 * file, the styleQML column of a GeoPackage's layer_styles table, and a <maplayer> of a project.
 * The element names and attributes are those QGIS 3.22 writes (QgsMapLayer::exportNamedStyle);
 * QGIS gives every element and attribute left out its default. Module prefix qml_. */
#ifndef SPATE_QML_H
#define SPATE_QML_H

#include <cpl_minixml.h>
#include <stddef.h>
#include <stdint.h>

/* the QGIS version the styles are written for (QGIS reads a style's version to upgrade it) */
#define QML_QGIS_VERSION "3.22.0"

/* A 5-class ColorBrewer ramp (colorbrewer2.org), light to dark or as named. */
typedef struct {
    const char *name;
    uint8_t rgb[5][3];
} qml_ramp;

extern const qml_ramp qml_blues, qml_pubu, qml_gnbu, qml_purples, qml_ylorrd, qml_orrd,
    qml_rdylbu;

/* The colour at t in [0, 1] along ramp r (linear between its 5 classes; t is clamped). */
void qml_ramp_at(const qml_ramp *r, double t, uint8_t rgb[3]);

/* An element `name` appended to parent's children (parent may be NULL: a new root). */
CPLXMLNode *qml_node(CPLXMLNode *parent, const char *name);
/* Adds attribute `name` to n with the printf-formatted value; returns n. */
CPLXMLNode *qml_set(CPLXMLNode *n, const char *name, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
/* An element `name` with the printf-formatted text appended to parent; returns it. */
CPLXMLNode *qml_text(CPLXMLNode *parent, const char *name, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
/* QGIS's <Option name= value= type=/> appended to parent (an <Option type="Map">). */
void qml_option(CPLXMLNode *parent, const char *name, const char *value, const char *type);

/* The root of a style: <qgis version=QML_QGIS_VERSION styleCategories="AllStyleCategories">.
 * Free with CPLDestroyXMLNode. */
CPLXMLNode *qml_style(void);

/* The document of root (a style or a project) as QGIS writes it: its DOCTYPE line, then the
 * elements. Returns a malloc'ed string (free()), or NULL when out of memory. */
char *qml_document(const CPLXMLNode *root);

/* Appends a deep copy of every element child of `style` (a style's <qgis>: its attributes are
 * not copied) to dest, the way a project's <maplayer> holds a layer's style. 0, or -1 when
 * style is not a <qgis> element. */
int qml_embed(CPLXMLNode *dest, const CPLXMLNode *style);

#endif
