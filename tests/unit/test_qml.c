/* Unit tests of common/qml.c: the ramps' colours, the document QGIS reads (DOCTYPE, escaping by
 * GDAL's serialiser) and the copy of a style's elements into a project layer. */
#include "../../common/qml.h"

#include <cpl_conv.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>
#include <stdlib.h>
#include <string.h>

/* The ramp's ends are its first and last class, the middle its third, halfway between two
 * classes the rounded mean; t outside [0, 1] (or NaN) is clamped. */
static void test_ramp_at(void **state) {
    (void)state;
    uint8_t c[3];
    qml_ramp_at(&qml_blues, 0, c);
    assert_memory_equal(c, qml_blues.rgb[0], 3);
    qml_ramp_at(&qml_blues, 1, c);
    assert_memory_equal(c, qml_blues.rgb[4], 3);
    qml_ramp_at(&qml_ylorrd, 0.5, c);
    assert_memory_equal(c, qml_ylorrd.rgb[2], 3);
    qml_ramp_at(&qml_rdylbu, 0.125, c); /* halfway between classes 0 and 1 */
    for (int k = 0; k < 3; k++)
        assert_int_equal(c[k], (qml_rdylbu.rgb[0][k] + qml_rdylbu.rgb[1][k] + 1) / 2);
    qml_ramp_at(&qml_blues, 7, c);
    assert_memory_equal(c, qml_blues.rgb[4], 3);
    qml_ramp_at(&qml_blues, -1, c);
    assert_memory_equal(c, qml_blues.rgb[0], 3);
    qml_ramp_at(&qml_blues, NAN, c);
    assert_memory_equal(c, qml_blues.rgb[0], 3);
}

/* A style's document starts with QGIS's DOCTYPE, carries the version, and escapes what XML
 * needs escaped in attributes and text; GDAL parses it back to the same values. */
static void test_document(void **state) {
    (void)state;
    CPLXMLNode *q = qml_style();
    CPLXMLNode *r = qml_set(qml_node(q, "renderer-v2"), "attr", "coalesce(\"damage\", %d)", -1);
    qml_text(r, "label", "%s", "A & B < C");
    qml_option(qml_set(qml_node(r, "Option"), "type", "Map"), "color", "1,2,3,255", "QString");
    char *doc = qml_document(q);
    assert_non_null(doc);
    assert_true(strncmp(doc, "<!DOCTYPE qgis PUBLIC 'http://mrcc.com/qgis.dtd' 'SYSTEM'>\n", 59) == 0);
    assert_non_null(strstr(doc, "version=\"" QML_QGIS_VERSION "\""));
    assert_non_null(strstr(doc, "attr=\"coalesce(&quot;damage&quot;, -1)\""));
    assert_non_null(strstr(doc, "A &amp; B &lt; C"));
    CPLXMLNode *back = CPLParseXMLString(doc);
    assert_non_null(back);
    const CPLXMLNode *root = CPLGetXMLNode(back, "=qgis");
    assert_non_null(root);
    assert_string_equal(CPLGetXMLValue(root, "renderer-v2.attr", ""), "coalesce(\"damage\", -1)");
    assert_string_equal(CPLGetXMLValue(root, "renderer-v2.label", ""), "A & B < C");
    assert_string_equal(CPLGetXMLValue(root, "styleCategories", ""), "AllStyleCategories");
    CPLDestroyXMLNode(back);
    free(doc);
    CPLDestroyXMLNode(q);
}

/* qml_embed copies a style's elements, in order, without its attributes, and leaves the style
 * as it was; anything but a <qgis> element is refused. */
static void test_embed(void **state) {
    (void)state;
    CPLXMLNode *q = qml_style();
    qml_node(q, "pipe");
    qml_text(q, "blendMode", "0");
    CPLXMLNode *m = qml_node(NULL, "maplayer");
    qml_text(m, "id", "x");
    assert_int_equal(qml_embed(m, q), 0);
    const CPLXMLNode *c = m->psChild;
    assert_string_equal(c->pszValue, "id");
    assert_string_equal(c->psNext->pszValue, "pipe");
    assert_string_equal(c->psNext->psNext->pszValue, "blendMode");
    assert_null(c->psNext->psNext->psNext);
    assert_null(CPLGetXMLNode(m, "version"));
    assert_string_equal(CPLGetXMLValue(q, "version", ""), QML_QGIS_VERSION);
    assert_non_null(CPLGetXMLNode(q, "pipe"));
    assert_int_equal(qml_embed(m, m), -1);
    assert_int_equal(qml_embed(m, NULL), -1);
    CPLDestroyXMLNode(m);
    CPLDestroyXMLNode(q);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ramp_at),
        cmocka_unit_test(test_document),
        cmocka_unit_test(test_embed),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
