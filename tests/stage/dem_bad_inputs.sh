#!/bin/bash
# spate-dem on bad inputs: a DEM without a CRS, a missing DEM, a file that is no raster, a clip
# box off the DEM, an unknown CRS, a case without [terrain], an unwritable output. Each exits 1
# with an error naming the file (and the case line / both extents where it applies) and leaves an
# existing terrain.h5 byte-identical. Run from the repository root.
. "$(dirname "$0")/dem_common.bash"

reference_terrain
tif "$T/a.asc" "$T/nocrs.tif" ""

case_file "$T/nocrs.ini" "dem = nocrs.tif"
dem_fails nocrs "nocrs.tif: no coordinate reference system; assign one with gdal_translate -a_srs EPSG:"

case_file "$T/missing.ini" "dem = nosuch.tif"
dem_fails missing "nosuch.tif: cannot open the DEM: No such file or directory"

printf 'this is not a raster\n' >"$T/text.tif"
case_file "$T/text.ini" "dem = text.tif"
dem_fails text "text.tif: cannot open as a raster"

case_file "$T/clip.ini" "dem = dem.tif" "clip = 400000 4000000 400100 4000100"
dem_fails clip "clip.ini:6: [terrain] clip 400000.000 4000000.000 400100.000 4000100.000 does not overlap" \
    "dem.tif (extent 500000.000 5000000.000 500040.000 5000040.000 in WGS 84 / UTM zone 32N)"

case_file "$T/crs.ini" "dem = dem.tif" "crs = EPSG:999999"
dem_fails crs "crs.ini:6: [terrain] crs: cannot understand 'EPSG:999999'"

case_file "$T/feet.ini" "dem = dem.tif" "crs = EPSG:2263"
dem_fails feet "feet.ini:6: [terrain] crs: the target CRS" "needs metres"

printf '[domain]\ndim = 3\ndx = 10\n[run]\nt_end = 1\n' >"$T/noterrain.ini"
dem_fails noterrain "noterrain.ini: no [terrain] section"

case_file "$T/area.ini" "dem = dem.tif" "study_area = nosuch.geojson"
dem_fails area "nosuch.geojson: cannot open"

# a cell wider than the DEM (once "every cell NODATA")
case_file "$T/wide.ini" "dem = dem.tif" "cell = 1e9"
dem_fails wide "wide.ini:6: [terrain] cell = 1e+09 m is wider than the DEM dem.tif (40.000 x 40.000 m"

# values that are not elevations: an undeclared float nodata (3.4e38 everywhere but one cell)
# and one cell of 1e39 (beyond float32: inf or its largest value), once stored as terrain
asc "$T/big.asc" 4 4 500000 5000000 10 "3.4e38 3.4e38 3.4e38 3.4e38" "3.4e38 3.4e38 3.4e38 3.4e38" \
    "3.4e38 3.4e38 3.4e38 3.4e38" "3.4e38 3.4e38 3.4e38 5"
gdal_translate -q -ot Float32 -a_srs EPSG:32632 "$T/big.asc" "$T/big.tif"
case_file "$T/big.ini" "dem = big.tif"
dem_fails big "big.tif: cell (row 0, column 0) at map (500005.00, 5000035.00) holds 3.4e+38 m, not an elevation"
asc "$T/inf.asc" 4 4 500000 5000000 10 "1 2 3 4" "5 6 1e39 8" "9 10 11 12" "13 14 15 16"
gdal_translate -q -ot Float32 -a_srs EPSG:32632 "$T/inf.asc" "$T/inf.tif"
case_file "$T/inf.ini" "dem = inf.tif"
dem_fails inf "inf.tif: cell (row 1, column 2)" "not an elevation"

checks=$((checks + 1))
run_dem "$T" --output nodir/terrain.h5 good.ini
[ $rc -eq 1 ] || fail "unwritable output: exit $rc, expected 1"
grep -q "nodir/terrain.h5" "$T/out" || fail "unwritable output: message: $(cat "$T/out")"

finish dem_bad_inputs
