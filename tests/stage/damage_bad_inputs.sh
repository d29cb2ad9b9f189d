#!/bin/bash
# Black-box test of spate-damage on bad inputs, run from the repository root:
#   tests/stage/damage_bad_inputs.sh (KEEP=1 keeps the folder)
# Every bad input must exit 1 with an error naming the file and the feature (or file:line),
# and leave the outputs of the previous good run byte-identical, with no tmp file left.
cd "$(dirname "$0")/../.." || exit 1
. tests/stage/damage_common.bash

write_grids "$T/grids.h5"
S1=$(feature S1 '"type": "HV"' 500000 5000030 500010 5000040)
B1=$(feature B1 '"class": "residential"' 500010 5000020 500020 5000030)
collection "$T/subs.geojson" "$S1"
collection "$T/blds.geojson" "$B1"
write_case "$T/case.ini" "substations = subs.geojson" "buildings = blds.geojson"
run_damage --grids grids.h5 case.ini
[ $rc -eq 0 ] || fail "good case exited $rc: $(cat "$T/out")"
mkdir -p "$T/ref"
cp "$T"/damage/* "$T/ref/"

# bad NAME.ini EXPECT...: runs the case (written beforehand) and checks the error and that
# the outputs did not change
bad() {
    local name=$1
    shift
    checks=$((checks + 1))
    run_damage --grids "${GRIDS:-grids.h5}" "$name"
    [ $rc -eq 1 ] || fail "$name: exited $rc, expected 1: $(cat "$T/out")"
    grep -q "error" "$T/out" || fail "$name: no error message: $(cat "$T/out")"
    expect_in "$T/out" "$@"
    for f in "$T"/ref/*; do
        cmp -s "$f" "$T/damage/$(basename "$f")" || fail "$name: $(basename "$f") changed"
    done
    [ "$(ls "$T/damage" | wc -l)" -eq "$(ls "$T/ref" | wc -l)" ] ||
        fail "$name: files left in damage/: $(ls "$T/damage")"
}

# asset outside the grid
collection "$T/outside.geojson" "$S1" "$(feature far '"type": "MV"' 600000 5000000 600010 5000010)"
write_case "$T/outside.ini" "substations = outside.geojson"
bad outside.ini "outside.geojson: feature 'far' lies outside the grid" "grid x 500000.0 to 500040.0"

# polygons with no cell: on a cell without terrain, and one of zero area
collection "$T/nodata.geojson" "$(feature hole '"class": "residential"' 500001 5000001 500009 5000009)"
write_case "$T/nodata.ini" "buildings = nodata.geojson"
bad nodata.ini "nodata.geojson: feature 'hole' covers only grid cells without terrain"
collection "$T/flat.geojson" "$(feature flat '"type": "LV"' 500011 5000011 500019 5000011)"
write_case "$T/flat.ini" "substations = flat.geojson"
bad flat.ini "flat.geojson: feature 'flat' covers no grid cell (polygon area 0 m2)"

# unknown type and class, missing attribute, a line instead of a polygon
collection "$T/type.geojson" "$S1" "$(feature S9 '"type": "XV"' 500010 5000030 500020 5000040)"
write_case "$T/type.ini" "substations = type.geojson"
bad type.ini "type.geojson: feature 'S9': unknown substation type 'XV' in field 'type'" \
    "expected HV, MV, LV, or 1, 2, 3"
write_case "$T/attr.ini" "substations = subs.geojson" "type_attribute = voltage"
bad attr.ini "subs.geojson: feature 'S1' has no field 'voltage'"
collection "$T/class.geojson" "$(feature castle '"class": "castle"' 500010 5000020 500020 5000030)"
write_case "$T/class.ini" "buildings = class.geojson"
bad class.ini "class.geojson: feature 'castle': unknown class 'castle'" \
    "residential, residential_landuse, commercial, industrial, transport, infrastructure, agriculture"
cat >"$T/line.geojson" <<'EOF'
{"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {"name": "L1", "type": "HV"},
 "geometry": {"type": "LineString", "coordinates": [[500001, 5000031], [500009, 5000039]]}}]}
EOF
write_case "$T/line.ini" "substations = line.geojson"
bad line.ini "line.geojson: feature 'L1' is not a polygon"

# missing files: assets, curves, grids
write_case "$T/missing.ini" "substations = nope.geojson"
bad missing.ini "missing.ini:11: [damage] substations: nope.geojson: cannot open"
write_case "$T/nocurves.ini" "buildings = blds.geojson" "curves = nope.csv"
bad nocurves.ini "nocurves.ini:11: [damage] curves: nope.csv: cannot open"
GRIDS=run/nope.h5 bad case.ini "run/nope.h5"

# malformed curves file: file:line
cat >"$T/bad.csv" <<'EOF'
source,x
currency,EUR
price_year,2010
depth_m,residential
max_damage_m2,842
0,0
1,1.4
EOF
write_case "$T/badcurves.ini" "buildings = blds.geojson" "curves = bad.csv"
bad badcurves.ini "bad.csv:7: class residential: damage fraction '1.4' is not a number in [0, 1]"

# no [damage] section, an empty one, a bad key
printf '[domain]\ndim = 3\ndx = 1\n\n[run]\nt_end = 1\n\n[terrain]\ndem = dem.tif\n' >"$T/nodamage.ini"
bad nodamage.ini "nodamage.ini: no [damage] section"
write_case "$T/empty.ini" "currency = EUR"
bad empty.ini "empty.ini:11: [damage] needs substations = FILE or buildings = FILE"
write_case "$T/key.ini" "substation = subs.geojson"
bad key.ini "key.ini:12:" "unknown key 'substation' in [damage]"

# the output folder is a file
checks=$((checks + 1))
touch "$T/afile"
run_damage --grids grids.h5 --outdir afile case.ini
[ $rc -eq 1 ] || fail "outdir is a file: exit $rc, expected 1"
expect_in "$T/out" "afile: not a folder"

finish damage_bad_inputs
