#!/bin/bash
# Black-box test of spate-qgis on spate-maxfields' rasters of a known grid and spate-damage's
# GeoPackage (tests/stage/qgis_common.bash): every style and the project are well-formed XML
# (xmllint); every map gets the renderer of its kind, a ramp's range follows the map's GDAL
# statistics (top = the maximum; bottom = 0 for depths and speeds, the minimum for times and
# levels), hazard_class's classes are its colour table's colours and its CLASS_<k> names; the
# project holds every layer with its source relative to the project's folder, the damage layers
# with the styles of the GeoPackage's layer_styles table, the flood maps one at a time with
# max_depth shown, the hillshade at the bottom, the maps' CRS; a rerun writes the same bytes;
# without terrain.tif or --damage the project goes without them, saying so.
#   tests/stage/qgis_project.sh   (KEEP=1 keeps the scratch folder)
source "$(dirname "$0")/qgis_common.bash"

M=$S/maps
MAPS="max_depth max_q max_speed max_level arrival_time time_of_max_depth wet_duration
      hazard_rating hazard_class depth_20 q_20 terrain"
echo "not a map" >"$M/notes.tif.txt"
gdal_translate -q "$M/max_depth.tif" "$M/my_own.tif"

# ---- the run
checks=$((checks + 1))
aux_before=$(ls "$M"/*.aux.xml 2>/dev/null) # spate-maxfields' map PNGs carry their CRS in one
run_qgis --maps maps --damage damage.gpkg --output study.qgs
[ $rc -eq 0 ] || { echo "FAIL: run exited $rc: $(cat "$T/out")"; exit 1; }
for m in $MAPS; do [ -s "$M/$m.qml" ] || fail "$m.qml not written"; done
[ -s "$S/study.qgs" ] || fail "study.qgs not written"
[ -e "$M/my_own.qml" ] && fail "my_own.qml written for a map spate-qgis does not know"
ls "$M"/*.tmp "$S"/*.tmp >/dev/null 2>&1 && fail "tmp files left: $(ls "$M"/*.tmp "$S"/*.tmp)"
[ "$(ls "$M"/*.aux.xml 2>/dev/null)" = "$aux_before" ] ||
    fail "side-car files written into the maps folder: $(ls "$M"/*.aux.xml)"
expect_in "$T/out" "maps/my_own.tif: not a map spate-qgis knows: left out" \
    "study.qgs: project 'study': 12 maps (the terrain's hillshade among them), 2 damage layers"

checks=$((checks + 1))
for f in "$M"/*.qml "$S/study.qgs"; do
    xmllint --noout "$f" 2>"$T/xml" || fail "$(basename "$f") is not well-formed XML: $(cat "$T/xml")"
done
head -1 "$M/max_depth.qml" | grep -qF "<!DOCTYPE qgis PUBLIC 'http://mrcc.com/qgis.dtd' 'SYSTEM'>" ||
    fail "max_depth.qml does not start with QGIS's DOCTYPE"

# ---- the renderers and the ramps' ranges against GDAL's statistics of each map
R=/qgis/pipe/rasterrenderer
for m in $MAPS; do
    checks=$((checks + 1))
    case $m in
    terrain) want=hillshade ;;
    hazard_class) want=paletted ;;
    *) want=singlebandpseudocolor ;;
    esac
    got=$(xp "$M/$m.qml" "$R/@type")
    [ "$got" = "$want" ] || { fail "$m.qml: renderer '$got', expected '$want'"; continue; }
    [ "$want" = singlebandpseudocolor ] || continue
    lo=$(xp "$M/$m.qml" "$R/@classificationMin")
    hi=$(xp "$M/$m.qml" "$R/@classificationMax")
    smax=$(stat_of "$M/$m.tif" STATISTICS_MAXIMUM)
    smin=$(stat_of "$M/$m.tif" STATISTICS_MINIMUM)
    near "$hi" "$smax" || fail "$m.qml: the ramp's top $hi is not the map's maximum $smax"
    case $m in
    arrival_time | time_of_max_depth | max_level) near "$lo" "$smin" ||
        fail "$m.qml: the ramp's bottom $lo is not the map's minimum $smin" ;;
    *) [ "$lo" = 0 ] || fail "$m.qml: the ramp's bottom $lo is not 0" ;;
    esac
    n=$(xmllint --xpath "count($R/rastershader/colorrampshader/item)" "$M/$m.qml")
    [ "$n" = 5 ] || fail "$m.qml: $n ramp items, expected 5"
    first=$(xp "$M/$m.qml" "$R/rastershader/colorrampshader/item[1]/@value")
    last=$(xp "$M/$m.qml" "$R/rastershader/colorrampshader/item[5]/@value")
    near "$first" "$lo" && near "$last" "$hi" || fail "$m.qml: items $first .. $last, range $lo .. $hi"
done
# the known values of the grid (maxfields_mkgrids.c): max depth 1.5 m at B, arrival from 10 s
near "$(xp "$M/max_depth.qml" "$R/@classificationMax")" 1.5 || fail "max_depth.qml: top is not 1.5"
near "$(xp "$M/arrival_time.qml" "$R/@classificationMin")" 10 || fail "arrival_time.qml: bottom is not 10"
expect_in "$M/max_depth.qml" '<item value="0" color="#deebf7" alpha="255" label="0 m" />' \
    '<pixelListEntry min="0" max="0" percentTransparent="100" />'
expect_in "$M/arrival_time.qml" 'label="10 s"' 'color="#d7191c"'
grep -q pixelListEntry "$M/arrival_time.qml" && fail "arrival_time.qml: the value 0 is made transparent"
expect_in "$T/out" "max_depth.qml: Blues ramp from 0 to 1.5 m (the file's statistics)"

# a map without stored statistics (gdalwarp copies no band metadata): computed, the same range,
# and nothing written beside the map
checks=$((checks + 1))
mkdir -p "$T/st"
gdalwarp -q "$M/max_speed.tif" "$T/st/max_speed.tif"
gdalinfo "$T/st/max_speed.tif" | grep -q STATISTICS_ && fail "the test's copy of max_speed has statistics"
(cd "$T/st" && "$BIN" --maps . --output p.qgs >"$T/out2" 2>&1) || fail "run without statistics failed: $(cat "$T/out2")"
grep -q "max_speed.qml: YlOrRd ramp from 0 to .* m/s (computed statistics)" "$T/out2" ||
    fail "statistics not computed: $(cat "$T/out2")"
[ "$(xp "$T/st/max_speed.qml" "$R/@classificationMax")" = "$(xp "$M/max_speed.qml" "$R/@classificationMax")" ] ||
    fail "computed and stored statistics give different ramps"
ls "$T/st" | grep -q aux.xml && fail "side-car written beside a map without statistics: $(ls "$T/st")"
expect_in "$T/out2" "terrain.tif: not found: the project has no hillshade"

# ---- hazard_class: the colour table's colours and the class names (CLASS_<k>), 0 (dry) not drawn
checks=$((checks + 1))
info=$(gdalinfo "$M/hazard_class.tif")
for k in 1 2 3 4; do
    rgb=$(printf '%s\n' "$info" | sed -n "s/^ *$k: \([0-9]*\),\([0-9]*\),\([0-9]*\),[0-9]*$/\1 \2 \3/p" | head -1)
    # shellcheck disable=SC2086 # three numbers
    hex=$(printf '#%02x%02x%02x' $rgb)
    name=$(printf '%s\n' "$info" | sed -n "s/^ *CLASS_$k=//p")
    e="$R/colorPalette/paletteEntry[@value='$k']"
    [ "$(xp "$M/hazard_class.qml" "$e/@color")" = "$hex" ] ||
        fail "hazard_class.qml: class $k colour $(xp "$M/hazard_class.qml" "$e/@color"), the file's $hex"
    [ "$(xp "$M/hazard_class.qml" "$e/@label")" = "$name" ] ||
        fail "hazard_class.qml: class $k label '$(xp "$M/hazard_class.qml" "$e/@label")', the file's '$name'"
done
[ "$(xmllint --xpath "count($R/colorPalette/paletteEntry)" "$M/hazard_class.qml")" = 4 ] ||
    fail "hazard_class.qml: not 4 classes"
expect_in "$M/hazard_class.qml" 'label="extreme (danger for all)"'

# ---- the project: layers, sources, tree, styles, CRS
checks=$((checks + 1))
P=$S/study.qgs
n=$(xmllint --xpath "count(/qgis/projectlayers/maplayer)" "$P")
[ "$n" = 14 ] || fail "study.qgs: $n layers, expected 12 maps and 2 damage layers"
for m in $MAPS; do
    src=$(xp "$P" "/qgis/projectlayers/maplayer[id='spate_$m']/datasource")
    [ "$src" = "./maps/$m.tif" ] || fail "study.qgs: layer $m's source '$src', expected ./maps/$m.tif"
    [ -f "$S/$src" ] || fail "study.qgs: $src does not exist beside the project"
    [ "$(xp "$P" "/qgis/projectlayers/maplayer[id='spate_$m']/provider")" = gdal ] ||
        fail "study.qgs: layer $m's provider is not gdal"
    # the project's copy of the style is the .qml's renderer
    [ "$(xp "$P" "/qgis/projectlayers/maplayer[id='spate_$m']/pipe/rasterrenderer/@type")" = \
        "$(xp "$M/$m.qml" "$R/@type")" ] || fail "study.qgs: layer $m's renderer differs from $m.qml's"
done
for l in substations buildings; do
    L="/qgis/projectlayers/maplayer[id='spate_damage_$l']"
    [ "$(xp "$P" "$L/datasource")" = "./damage.gpkg|layername=$l" ] ||
        fail "study.qgs: $l's source '$(xp "$P" "$L/datasource")'"
    [ "$(xp "$P" "$L/provider")" = ogr ] || fail "study.qgs: $l's provider is not ogr"
    [ "$(xp "$P" "$L/@geometry")" = Polygon ] || fail "study.qgs: $l is not a polygon layer"
    [ "$(xp "$P" "$L/renderer-v2/@type")" = graduatedSymbol ] || fail "study.qgs: $l is not graduated"
    # the ranges are the GeoPackage's stored style's
    ogrinfo -ro -q -sql "SELECT styleQML FROM layer_styles WHERE f_table_name = '$l'" "$S/damage.gpkg" |
        sed -n '/<!DOCTYPE/,/<\/qgis>/p' | sed 's/^  styleQML (String) = //' >"$T/$l.qml"
    [ "$(xp "$P" "$L/renderer-v2/ranges/range[last()]/@label")" = \
        "$(xp "$T/$l.qml" "/qgis/renderer-v2/ranges/range[last()]/@label")" ] ||
        fail "study.qgs: $l's classes are not those of damage.gpkg's layer_styles"
done
[ "$(xp "$P" "/qgis/projectlayers/maplayer[id='spate_damage_buildings']/renderer-v2/ranges/range[last()]/@upper")" != "" ] ||
    fail "study.qgs: buildings without classes"
[ "$(xp "$P" "/qgis/properties/Paths/Absolute")" = false ] || fail "study.qgs: paths are not relative"
[ "$(xp "$P" "/qgis/projectCrs/spatialrefsys/authid")" = EPSG:32632 ] || fail "study.qgs: CRS is not EPSG:32632"
case $(xp "$P" "/qgis/projectCrs/spatialrefsys/wkt") in *'PROJCRS["WGS 84 / UTM zone 32N"'*) ;;
    *) fail "study.qgs: the project's CRS WKT is not UTM 32N" ;; esac
[ "$(xp "$P" "/qgis/title")" = study ] || fail "study.qgs: title '$(xp "$P" "/qgis/title")', expected the folder's name"
for k in xmin:500000 ymin:5000000 xmax:500060 ymax:5000040; do
    [ "$(xp "$P" "/qgis/ProjectViewSettings/DefaultViewExtent/@${k%%:*}")" = "${k#*:}" ] ||
        fail "study.qgs: view extent ${k%%:*} is not ${k#*:}"
done

# the layer tree: damage (shown), flood maps (one at a time: max_depth), the hillshade at the bottom
checks=$((checks + 1))
G="/qgis/layer-tree-group/layer-tree-group"
[ "$(xp "$P" "$G[1]/@name")" = damage ] || fail "study.qgs: the first group is not damage"
[ "$(xp "$P" "$G[1]/layer-tree-layer[1]/@name")" = substations ] || fail "study.qgs: substations not on top"
[ "$(xp "$P" "$G[2]/@name")" = "flood maps" ] || fail "study.qgs: the second group is not the flood maps"
[ "$(xp "$P" "$G[2]/@mutually-exclusive")" = 1 ] || fail "study.qgs: flood maps not one at a time"
[ "$(xmllint --xpath "count($G[2]/layer-tree-layer)" "$P")" = 11 ] || fail "study.qgs: not 11 flood maps"
[ "$(xp "$P" "$G[2]/layer-tree-layer[@checked='Qt::Checked']/@id")" = spate_max_depth ] ||
    fail "study.qgs: the map shown is not max_depth"
[ "$(xmllint --xpath "count($G[2]/layer-tree-layer[@checked='Qt::Checked'])" "$P")" = 1 ] ||
    fail "study.qgs: more than one flood map shown"
i=$(xp "$P" "$G[2]/@mutually-exclusive-child")
[ "$(xp "$P" "$G[2]/layer-tree-layer[$((i + 1))]/@id")" = spate_max_depth ] ||
    fail "study.qgs: mutually-exclusive-child $i is not max_depth"
[ "$(xp "$P" "/qgis/layer-tree-group/layer-tree-layer[last()]/@id")" = spate_terrain ] ||
    fail "study.qgs: the hillshade is not at the bottom"
[ "$(xp "$P" "$G[2]/layer-tree-layer[last()]/@id")" = spate_q_20 ] ||
    fail "study.qgs: depth_20/q_20 are not last among the flood maps"

# ---- a rerun writes the same bytes; --title; a project folder that does not hold the maps
checks=$((checks + 1))
before=$(snapshot "$S")
run_qgis --maps maps --damage damage.gpkg --output study.qgs -q
[ $rc -eq 0 ] && [ ! -s "$T/out" ] || fail "quiet rerun: exit $rc, printed $(cat "$T/out")"
[ "$(snapshot "$S")" = "$before" ] || fail "a rerun changed the outputs"
run_qgis --maps maps --output study.qgs --title "Valley flood"
[ "$(xp "$P" "/qgis/title")" = "Valley flood" ] || fail "--title not the project's title"
[ "$(xmllint --xpath "count(/qgis/projectlayers/maplayer[@type='vector'])" "$P")" = 0 ] ||
    fail "without --damage the project has damage layers"
mkdir -p "$T/elsewhere"
run_qgis --maps maps --output "$T/elsewhere/p.qgs"
[ $rc -eq 0 ] || fail "project elsewhere: exit $rc: $(cat "$T/out")"
expect_in "$T/out" "maps/max_depth.tif: not inside the project's folder"
[ "$(xp "$T/elsewhere/p.qgs" "/qgis/projectlayers/maplayer[id='spate_max_depth']/datasource")" = \
    "$(cd "$M" && pwd -P)/max_depth.tif" ] || fail "a map outside the project's folder is not absolute"

# ---- without terrain.tif: no hillshade, said so
checks=$((checks + 1))
rm "$M/terrain.tif"
run_qgis --maps maps --output study.qgs
[ $rc -eq 0 ] || fail "without terrain.tif: exit $rc"
expect_in "$T/out" "maps/terrain.tif: not found: the project has no hillshade of the terrain"
grep -q "spate_terrain" "$P" && fail "study.qgs has a terrain layer without terrain.tif"

finish qgis_project
