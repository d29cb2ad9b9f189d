#!/usr/bin/python3
"""QGIS bench: a study's QGIS project (spate-qgis) opened by real QGIS (Debian's python3-qgis,
QGIS 3.22, offscreen), bench/cases/95_qgis_demo.sh.

Reads --project (the demo's study.qgs) and writes to OUT:
  qgis_demo.csv      one row per layer: kind, renderer, range or classes, the checks
  qgis_demo_map.png  the project as it opens (its visible layers, in its extent) with its legend
  qgis_demo_maps.png max depth, max speed, hazard class and arrival time, each over the
                     hillshade under the damage layers, each with its legend
  qgis_demo.md       the section of docs/benchmarks.md

Checks (each failure names the layer, and the script exits 1):
  - QGIS reads the project, and every layer of it is valid (its file opens);
  - every source in the project file is a path relative to the project's folder ("./...");
  - every layer has spate's style, not QGIS's default: the hillshade renderer on the terrain, a
    paletted renderer with named classes on hazard_class, a pseudocolour ramp on the other maps
    (at the styles' opacity 0.8; QGIS's default is 1), a graduated renderer on the damage layers;
  - a ramp spans the map's statistics as QGIS computes them (exact, whole raster): its top is
    the maximum, its bottom 0 or the minimum (relative tolerance 1e-6);
  - each map opened alone (QgsRasterLayer of its file) gets the same style from the .qml beside
    it, and each damage layer opened alone (QgsVectorLayer of the GeoPackage) the same renderer
    from the GeoPackage's layer_styles table."""
import os
import sys
import time
import xml.etree.ElementTree as ET

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib as bl  # noqa: E402

from qgis.core import (  # noqa: E402
    QgsApplication, QgsLayerTree, QgsLayoutExporter, QgsLayoutItemLabel, QgsLayoutItemLegend,
    QgsLayoutItemMap, QgsLayoutPoint, QgsLegendStyle, QgsLayoutSize, QgsPrintLayout, QgsProject,
    QgsRasterBandStats, QgsRasterLayer, QgsUnitTypes, QgsVectorLayer)
from qgis.PyQt.QtCore import QSize  # noqa: E402
from qgis.PyQt.QtGui import QFont  # noqa: E402

RAMP_TOL = 1e-6
OPACITY = 0.8  # the flood maps' opacity in spate-qgis' styles
PANELS = ("max_depth", "max_speed", "hazard_class", "arrival_time")
DPI = 110
LEGEND_PT = 7


def stem(layer):
    """The map file's name without .tif (max_depth), or the GeoPackage layer's name."""
    src = layer.source()
    if "|layername=" in src:
        return src.split("|layername=")[1].split("|")[0]
    return os.path.splitext(os.path.basename(src))[0]


def expected_renderer(layer):
    if isinstance(layer, QgsVectorLayer):
        return "graduatedSymbol"
    return {"terrain": "hillshade", "hazard_class": "paletted"}.get(stem(layer),
                                                                     "singlebandpseudocolor")


def raster_stats(layer):
    s = layer.dataProvider().bandStatistics(1, QgsRasterBandStats.Min | QgsRasterBandStats.Max,
                                            layer.extent(), 0)
    return s.minimumValue, s.maximumValue


def near(a, b):
    return abs(a - b) <= RAMP_TOL * (1 + abs(b))


def check_ramp(layer, row, fails):
    r = layer.renderer()
    lo, hi = r.classificationMin(), r.classificationMax()
    smin, smax = raster_stats(layer)
    items = r.shader().rasterShaderFunction().colorRampItemList()
    row.update(range_lo=lo, range_hi=hi, stats_min=smin, stats_max=smax, classes=len(items))
    if len(items) < 2 or any(b.value <= a.value for a, b in zip(items, items[1:])):
        fails.append(f"{layer.name()}: the ramp has {len(items)} items or they do not increase")
    if not near(hi, smax) and not (smax <= smin and hi > lo):
        fails.append(f"{layer.name()}: the ramp's top {hi:.9g} is not the maximum {smax:.9g}")
    if not (near(lo, 0) or near(lo, smin)):
        fails.append(f"{layer.name()}: the ramp's bottom {lo:.9g} is neither 0 nor the minimum "
                     f"{smin:.9g}")
    if not near(r.opacity(), OPACITY):
        fails.append(f"{layer.name()}: opacity {r.opacity()} (spate's style: {OPACITY})")


def check_palette(layer, row, fails):
    r = layer.renderer()
    classes = r.classes()
    row.update(classes=len(classes), labels="; ".join(c.label for c in classes))
    if not classes or any(not c.label for c in classes):
        fails.append(f"{layer.name()}: {len(classes)} classes, or one without a name")
    if not near(r.opacity(), OPACITY):
        fails.append(f"{layer.name()}: opacity {r.opacity()} (spate's style: {OPACITY})")


def check_graduated(layer, row, fails):
    ranges = layer.renderer().ranges()
    row.update(classes=len(ranges), labels="; ".join(x.label() for x in ranges),
               field=layer.renderer().classAttribute())
    if len(ranges) < 1:
        fails.append(f"{layer.name()}: a graduated renderer without classes")


def check_alone(layer, row, fails):
    """The layer opened alone gets its style from beside it (.qml) or from its GeoPackage."""
    if isinstance(layer, QgsVectorLayer):
        alone = QgsVectorLayer(layer.source(), "alone", "ogr")
        got = alone.renderer().type() if alone.isValid() and alone.renderer() else "invalid"
        same = got == layer.renderer().type() and \
            len(alone.renderer().ranges()) == len(layer.renderer().ranges())
        where = "layer_styles"
    else:
        alone = QgsRasterLayer(layer.source(), "alone", "gdal")
        got = alone.renderer().type() if alone.isValid() and alone.renderer() else "invalid"
        same = got == layer.renderer().type() and near(alone.renderer().opacity(),
                                                       layer.renderer().opacity())
        where = os.path.splitext(os.path.basename(layer.source()))[0] + ".qml"
    row["alone"] = got
    if not same:
        fails.append(f"{layer.name()}: opened alone it gets '{got}', not its style from {where}")


def check_layer(layer, row, fails):
    row.update(kind="vector" if isinstance(layer, QgsVectorLayer) else "raster",
               valid=layer.isValid())
    if not layer.isValid():
        fails.append(f"{layer.name()}: not valid (source {layer.source()})")
        return
    r = layer.renderer()
    row["renderer"] = r.type() if r else "none"
    want = expected_renderer(layer)
    if not r or r.type() != want:
        fails.append(f"{layer.name()}: renderer '{row['renderer']}', not spate's '{want}' "
                     "(no style, or QGIS's default)")
        return
    {"singlebandpseudocolor": check_ramp, "paletted": check_palette,
     "graduatedSymbol": check_graduated}.get(want, lambda *a: None)(layer, row, fails)
    check_alone(layer, row, fails)


def check_sources(path, fails):
    """Every <datasource> of the project file is relative ("./")."""
    srcs = [e.text or "" for e in ET.parse(path).getroot().iter("datasource")]
    for s in srcs:
        if not s.startswith("./"):
            fails.append(f"{path}: the datasource '{s}' is not relative to the project's folder")
    return len(srcs)


# --- rendering -------------------------------------------------------------------------------
def add_label(layout, text, x, y, w, size):
    lab = QgsLayoutItemLabel(layout)
    lab.setText(text)
    f = QFont("DejaVu Sans")
    f.setPointSizeF(size)
    lab.setFont(f)
    layout.addLayoutItem(lab)
    lab.attemptMove(QgsLayoutPoint(x, y, QgsUnitTypes.LayoutMillimeters))
    lab.attemptResize(QgsLayoutSize(w, 2 * size, QgsUnitTypes.LayoutMillimeters))


def add_map(layout, layers, extent, x, y, w, h, legend_layers, legend_title):
    """A map item of `layers` (top first) at (x, y) mm, size w x h, and a legend of
    legend_layers at its right."""
    m = QgsLayoutItemMap(layout)
    m.attemptMove(QgsLayoutPoint(x, y, QgsUnitTypes.LayoutMillimeters))
    m.attemptResize(QgsLayoutSize(w, h, QgsUnitTypes.LayoutMillimeters))
    m.setLayers(layers)
    m.setKeepLayerSet(True)
    m.setExtent(extent)
    m.setFrameEnabled(True)
    layout.addLayoutItem(m)
    leg = QgsLayoutItemLegend(layout)
    leg.setTitle(legend_title)
    leg.setAutoUpdateModel(False)
    root = QgsLayerTree()
    for lay in legend_layers:
        root.addLayer(lay)
    leg.model().setRootGroup(root)
    leg.setLinkedMap(m)
    small = QFont("DejaVu Sans")
    small.setPointSizeF(LEGEND_PT)
    for part in (QgsLegendStyle.Subgroup, QgsLegendStyle.SymbolLabel):
        leg.rstyle(part).setFont(small)
    layout.addLayoutItem(leg)
    leg.attemptMove(QgsLayoutPoint(x + w + 2, y, QgsUnitTypes.LayoutMillimeters))
    leg.adjustBoxSize()
    return m, leg, root


def export(layout, path):
    """The layout's page as a PNG at DPI (rendered to an image and saved by Qt: the exporter's
    own PNG path would try to georeference the file through GDAL, which cannot update a PNG)."""
    t0 = time.time()
    img = QgsLayoutExporter(layout).renderPageToImage(0, QSize(), DPI)
    ok = not img.isNull() and img.save(path, "PNG")
    return ok, time.time() - t0


def new_layout(project, w, h):
    lay = QgsPrintLayout(project)
    lay.initializeDefaults()
    lay.pageCollection().page(0).setPageSize(QgsLayoutSize(w, h, QgsUnitTypes.LayoutMillimeters))
    return lay


def render_project(project, out, title):
    """The project's visible layers in its default view, with their legend."""
    visible = project.layerTreeRoot().checkedLayers()
    extent = project.viewSettings().defaultViewExtent()
    lay = new_layout(project, 250, 120)
    add_label(lay, title, 5, 3, 240, 11)
    keep = add_map(lay, visible, extent, 5, 12, 150, 75 * extent.height() / extent.width() * 2,
                   visible, "")
    ok, dt = export(lay, os.path.join(out, "qgis_demo_map.png"))
    del keep
    return ok, dt, [lyr.name() for lyr in visible]


def render_panels(project, out):
    by = {stem(lyr): lyr for lyr in project.mapLayers().values()}
    damage = [lyr for lyr in project.layerTreeRoot().layerOrder() if isinstance(lyr, QgsVectorLayer)]
    terrain = [by["terrain"]] if "terrain" in by else []
    extent = project.viewSettings().defaultViewExtent()
    w, gap = 110, 75  # mm: a map, and the room for its legend
    h = w * extent.height() / extent.width()
    lay = new_layout(project, 2 * (w + gap) + 5, 2 * (h + 12) + 6)
    keep = []
    for k, name in enumerate(p for p in PANELS if p in by):
        x, y = 5 + (k % 2) * (w + gap), 4 + (k // 2) * (h + 12)
        add_label(lay, by[name].name(), x, y, w, 9)
        keep.append(add_map(lay, damage + [by[name]] + terrain, extent, x, y + 6, w, h,
                            [by[name]], ""))
    ok, dt = export(lay, os.path.join(out, "qgis_demo_maps.png"))
    return ok, dt


# --- main ------------------------------------------------------------------------------------
def main():
    ap = bl.case_arguments(res=False, mode_default="quick")
    ap.add_argument("--project", required=True)
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    fails = []
    app = QgsApplication([], False)
    app.initQgis()
    t0 = time.time()
    project = QgsProject.instance()
    read = project.read(args.project)
    t_read = time.time() - t0
    rows = []
    if not read:
        fails.append(f"{args.project}: QGIS cannot read the project: {project.error()}")
    else:
        nsrc = check_sources(args.project, fails)
        for node in project.layerTreeRoot().findLayers():
            row = {"layer": node.name(), "shown": int(node.isVisible())}
            check_layer(node.layer(), row, fails)
            rows.append(row)
        if nsrc != len(rows):
            fails.append(f"{args.project}: {nsrc} datasources but {len(rows)} layers in its tree")
    cols = ["layer", "kind", "shown", "valid", "renderer", "field", "range_lo", "range_hi",
            "stats_min", "stats_max", "classes", "labels", "alone"]
    bl.write_csv(os.path.join(args.out, "qgis_demo.csv"), cols, rows)
    t_map = t_panels = float("nan")
    shown = []
    if read:
        ok, t_map, shown = render_project(project, args.out, project.title())
        ok2, t_panels = render_panels(project, args.out)
        if not ok or not ok2:
            fails.append("QGIS could not render the layouts to PNG")
    write_md(args, rows, fails, t_read, t_map, t_panels, shown)
    app.exitQgis()
    return bl.exit_status("qgis_demo", fails)


def write_md(args, rows, fails, t_read, t_map, t_panels, shown):
    from qgis.core import Qgis
    md = ["## QGIS: the demo's project in real QGIS", "",
          f"`spate-qgis` writes a QGIS project (`{os.path.relpath(args.project, bl.ROOT)}`) and "
          "a `.qml` style beside every map; `spate-damage` writes the damage layers' style into "
          "the GeoPackage's `layer_styles` table. This case opens the project in QGIS "
          f"{Qgis.QGIS_VERSION} (Debian's python3-qgis, offscreen) and checks that every layer "
          "is valid, has spate's style (not QGIS's default), that a ramp spans the map's "
          "statistics as QGIS computes them (top = maximum, bottom = 0 or the minimum), that "
          "the project names every file by a relative path, and that each map or damage layer "
          "opened alone gets the same style (from its `.qml`, or from `layer_styles`). "
          "It then renders the project as it opens and four of its maps to PNG "
          "(QgsLayoutExporter).", "",
          f"Project read in {t_read:.2f} s; the map rendered in {t_map:.2f} s, the four panels "
          f"in {t_panels:.2f} s. Shown when the project opens: {', '.join(shown) or '-'}.", "",
          "| layer | kind | shown | renderer | range (QGIS statistics) | classes | opened alone |",
          "|---|---|---:|---|---|---|---|"]
    for r in rows:
        rng = ""
        if "range_lo" in r:
            rng = (f"{r['range_lo']:.4g} .. {r['range_hi']:.4g} "
                   f"({r['stats_min']:.4g} .. {r['stats_max']:.4g})")
        cls = r.get("labels") or (str(r["classes"]) if "classes" in r else "")
        md.append(f"| {r['layer']} | {r.get('kind', '')} | {'yes' if r.get('shown') else 'no'} "
                  f"| {r.get('renderer', '')} | {rng} | {cls} | {r.get('alone', '')} |")
    md += ["", "![the demo's QGIS project as it opens](img/qgis_demo_map.png)", "",
           "![four maps of the project, each over the hillshade](img/qgis_demo_maps.png)", "",
           "CSV: `bench/results/qgis_demo.csv`.", ""]
    bl.write_section(args.out, "qgis_demo", md, fails)


if __name__ == "__main__":
    sys.exit(main())
