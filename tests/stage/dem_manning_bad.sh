#!/bin/bash
# spate-dem on bad Manning maps ([terrain] manning_map): a raster without a CRS, a raster with
# n < 0, a raster of values 1 .. 16 (n above 0.5: land-use classes?), a polygon with n < 0, a layer without the attribute, a feature whose attribute is empty,
# a line feature, a missing file, a file that is neither raster nor vector, and a map that misses
# the terrain grid. Each exits 1 with an error naming the file (and the feature or the cell) and
# leaves an existing terrain.h5 byte-identical.
. "$(dirname "$0")/dem_common.bash"

reference_terrain

# bad NAME MAP EXPECT...: the case NAME.ini with manning_map = MAP must fail with every EXPECT
bad() {
    local name=$1 map=$2
    shift 2
    case_file "$T/$name.ini" "dem = dem.tif" "manning_map = $map"
    dem_fails "$name" "$@"
}

asc "$T/n.asc" 4 4 500000 5000000 10 "0.03 0.03 0.03 0.03" "0.03 0.03 0.03 0.03" \
    "0.03 0.03 0.03 -0.01" "0.03 0.03 0.03 0.03"
tif "$T/n.asc" "$T/nocrs.tif" ""
bad nocrs nocrs.tif "nocrs.tif: no coordinate reference system; assign one with gdal_translate -a_srs"

tif "$T/n.asc" "$T/neg.tif" EPSG:32632
bad negraster neg.tif "neg.tif: Manning n = -0.01 at 500035.000 5000015.000; n must lie in [0, 0.5]"

# a map of land-use classes (1 .. 16) given for one of n
bad classes dem.tif "dem.tif: Manning n = 1 at 500005.000 5000035.000; n must lie in [0, 0.5]" \
    "is it a map of land-use classes?"

rects "$T/negpoly.geojson" 32632 '"name":"a","manning":0.02|500000 5000000 500020 5000040' \
    '"name":"b","manning":-0.05|500020 5000000 500040 5000040'
bad negpoly negpoly.geojson "negpoly.geojson: feature 'b': Manning n = -0.05 (attribute 'manning'); n must lie in [0, 0.5]"

rects "$T/noattr.geojson" 32632 '"name":"a","n":0.02|500000 5000000 500040 5000040'
bad noattr noattr.geojson \
    "noattr.geojson: feature 'a' has no attribute 'manning' for the Manning n (fields: name, n)"

rects "$T/empty.geojson" 32632 '"name":"a","manning":0.02|500000 5000000 500020 5000040' \
    '"name":"b","manning":null|500020 5000000 500040 5000040'
bad empty empty.geojson "empty.geojson: feature 'b': field 'manning' is empty"

printf '{"type":"FeatureCollection","features":[{"type":"Feature","properties":{"name":"l","manning":0.03},"geometry":{"type":"LineString","coordinates":[[500000,5000000],[500040,5000040]]}}]}\n' \
    >"$T/line.geojson"
bad line line.geojson "line.geojson: feature 'l': a Manning map's features must be polygons"

bad missing nosuch.tif "nosuch.tif: cannot open the Manning map ([terrain] manning_map of" \
    "No such file or directory"

printf 'this is no map\n' >"$T/text.txt"
bad text text.txt "text.txt: the Manning map ([terrain] manning_map of" "is neither a raster nor a vector file"

rects "$T/far.geojson" 32632 '"name":"a","manning":0.02|600000 6000000 600020 6000040'
bad far far.geojson "far.geojson: the Manning map gives no value on the terrain grid"

finish dem_manning_bad
