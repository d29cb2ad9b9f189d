#!/bin/bash
# Black-box test of spate-qgis on bad inputs (tests/stage/qgis_common.bash): each must exit 1
# with an error naming the file and the cause, and leave the outputs of the previous good run
# (the styles beside the maps and the project) byte-identical, with no tmp file left. A
# GeoPackage without a layer_styles table is not an error: its layers get QGIS's default style,
# with a warning naming them.
#   tests/stage/qgis_bad_inputs.sh   (KEEP=1 keeps the scratch folder)
source "$(dirname "$0")/qgis_common.bash"

run_qgis --maps maps --damage damage.gpkg --output study.qgs
[ $rc -eq 0 ] || { echo "FAIL: the good run exited $rc: $(cat "$T/out")"; exit 1; }
good=$(snapshot "$S")

# bad WANT ARGS...: spate-qgis ARGS exits 1 with an error containing WANT, nothing changed
bad() {
    local want=$1
    shift
    checks=$((checks + 1))
    run_qgis "$@"
    [ $rc -eq 1 ] || fail "spate-qgis $*: exit $rc, expected 1: $(cat "$T/out")"
    grep -qF -- "spate-qgis: error: $want" "$T/out" ||
        fail "spate-qgis $*: no error '$want': $(cat "$T/out")"
    [ "$(snapshot "$S")" = "$good" ] || { fail "spate-qgis $*: the outputs changed or tmp files left:"
        diff <(echo "$good") <(snapshot "$S") | head -5; }
}

# the maps: a missing folder, one without a flood map, a map GDAL cannot read, a hazard_class
# without a colour table or without class names
bad "nope: cannot read the maps folder: No such file or directory" --maps nope --output study.qgs
mkdir -p "$T/empty"
cp "$S/maps/terrain.tif" "$T/empty/"
bad "$T/empty: no flood map" --maps "$T/empty" --output study.qgs
cp -r "$S/maps" "$T/broken"
echo "not a GeoTIFF" >"$T/broken/max_speed.tif"
bad "$T/broken/max_speed.tif: cannot open as a raster" --maps "$T/broken" --output study.qgs
rm -rf "$T/broken" && cp -r "$S/maps" "$T/broken"
gdal_translate -q -ot Byte -a_nodata 255 "$S/maps/max_depth.tif" "$T/broken/hazard_class.tif"
bad "$T/broken/hazard_class.tif: no colour table (spate-maxfields writes one)" --maps "$T/broken" --output study.qgs
# a colour table without class names: a VRT of hazard_class.tif with a table and nothing else
rm -rf "$T/broken" && cp -r "$S/maps" "$T/broken"
rm -f "$T/broken/hazard_class.tif" "$T/broken/hazard_class.tif.aux.xml"
cat >"$T/hc.vrt" <<EOF
<VRTDataset rasterXSize="6" rasterYSize="4">
  <SRS>EPSG:32632</SRS>
  <GeoTransform>500000, 10, 0, 5000040, 0, -10</GeoTransform>
  <VRTRasterBand dataType="Byte" band="1">
    <ColorInterp>Palette</ColorInterp>
    <ColorTable><Entry c1="255" c2="255" c3="255" c4="255"/><Entry c1="255" c2="0" c3="0" c4="255"/></ColorTable>
    <SimpleSource><SourceFilename>$S/maps/hazard_class.tif</SourceFilename><SourceBand>1</SourceBand></SimpleSource>
  </VRTRasterBand>
</VRTDataset>
EOF
gdal_translate -q "$T/hc.vrt" "$T/broken/hazard_class.tif"
gdalinfo "$T/broken/hazard_class.tif" | grep -q "Color Table" || fail "the test's hazard_class copy has no colour table"
gdalinfo "$T/broken/hazard_class.tif" | grep -q "Categories:\|CLASS_" && fail "the test's hazard_class copy has class names"
bad "$T/broken/hazard_class.tif: no value of its colour table has a class name" --maps "$T/broken" --output study.qgs

# the damage file: missing, not vector data, a stored style that is not XML
bad "nope.gpkg: cannot open: No such file or directory" --maps maps --damage nope.gpkg --output study.qgs
cp "$S/maps/max_depth.tif" "$T/raster.gpkg"
bad "$T/raster.gpkg: cannot open as a vector file" --maps maps --damage "$T/raster.gpkg" --output study.qgs
cp "$S/damage.gpkg" "$T/badstyle.gpkg"
ogrinfo -q -sql "UPDATE layer_styles SET styleQML = 'not a style' WHERE f_table_name = 'buildings'" \
    "$T/badstyle.gpkg" >/dev/null 2>&1
bad "$T/badstyle.gpkg: layer_styles: the style of layer buildings is not a QGIS style" \
    --maps maps --damage "$T/badstyle.gpkg" --output study.qgs

# the project: a folder that does not exist, a name taken by a folder
bad "$T/nowhere/p.qgs: the project's folder '$T/nowhere' cannot be used: No such file or directory" \
    --maps maps --output "$T/nowhere/p.qgs"
mkdir -p "$S/taken.qgs"
good=$(snapshot "$S")
bad "taken.qgs: exists and is not a plain file; nothing written" --maps maps --output taken.qgs

# a GeoPackage without layer_styles: QGIS's default style, a warning per layer, exit 0
checks=$((checks + 1))
cp "$S/damage.gpkg" "$T/nostyle.gpkg"
ogrinfo -q -sql "DROP TABLE layer_styles" "$T/nostyle.gpkg" >/dev/null 2>&1
run_qgis --maps maps --damage "$T/nostyle.gpkg" --output nostyle.qgs
[ $rc -eq 0 ] || fail "a GeoPackage without styles: exit $rc: $(cat "$T/out")"
expect_in "$T/out" "nostyle.gpkg: layer buildings has no style in its layer_styles table: QGIS draws it with its default" \
    "nostyle.gpkg: layer substations has no style"
[ "$(xmllint --xpath "count(/qgis/projectlayers/maplayer[@type='vector']/renderer-v2)" "$S/nostyle.qgs")" = 0 ] ||
    fail "nostyle.qgs: a renderer for a layer without a stored style"

finish qgis_bad_inputs
