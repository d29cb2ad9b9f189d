#!/bin/bash
# spate-extrude on bad usage and bad inputs: usage errors exit 2; a polygon outside the DEM, a
# level below the terrain, an unknown level attribute, a missing vector file, overlapping bodies,
# a missing terrain file and an unwritable output exit 1 with an error naming the file, feature
# and cause, and leave an existing scene.h5 byte-identical (no tmp file). Run from the
# repository root.
. "$(dirname "$0")/extrude_common.bash"

# --help and bad usage
check_help_and_usage --terrain --output --quiet --help
"$BIN" --terrain a.h5 --output a.h5 x.ini >/dev/null 2>&1
[ $? -eq 2 ] || fail "--terrain = --output: expected exit 2"

make_dem
geojson "$T/lake.geojson" "\"name\":\"north\",\"level\":105|$(poly 1 8 2 9)"
case_file "$T/good.ini" "[water:lake]" "polygons = lake.geojson"
make_terrain good.ini

# a good case (level from the attribute), quiet
checks=$((checks + 1))
run_extrude --quiet good.ini
[ $rc -eq 0 ] || fail "good case exited $rc: $(cat "$T/out")"
[ -s "$T/out" ] && fail "--quiet printed: $(cat "$T/out")"
[ -s "$T/scene.h5" ] || fail "good case wrote no scene.h5"
cp "$T/scene.h5" "$T/scene.ref"

# bad_case CASE EXPECT...: exit 1, every EXPECT in the output, scene.h5 unchanged
bad_case() {
    local name=$1
    shift
    checks=$((checks + 1))
    run_extrude "$name"
    [ $rc -eq 1 ] || fail "$name: exited $rc, expected 1: $(cat "$T/out")"
    grep -q "error" "$T/out" || fail "$name: no error message: $(cat "$T/out")"
    for want in "$@"; do
        grep -qF -- "$want" "$T/out" || fail "$name: message lacks '$want': $(cat "$T/out")"
    done
    cmp -s "$T/scene.h5" "$T/scene.ref" || fail "$name: scene.h5 changed"
    ls "$T"/*.tmp >/dev/null 2>&1 && fail "$name: left tmp files: $(ls "$T"/*.tmp)"
}

# a polygon outside the DEM
geojson "$T/far.geojson" '"name":"far"|{"type":"Polygon","coordinates":[[[600000,5000000],[600050,5000000],[600050,5000050],[600000,5000000]]]}'
case_file "$T/outside.ini" "[water:lake]" "polygons = far.geojson" "level = 105"
bad_case outside.ini "far.geojson: feature 'far'" "[water:lake]" "outside.ini:8" \
    "outside the DEM" "feature x 600000..600050" "terrain x 500000..500120, y 5000000..5000120"

# a level below the terrain everywhere in the polygon (lowest terrain 101 m)
case_file "$T/low.ini" "[water:lake]" "polygons = lake.geojson" "level = 100.5"
bad_case low.ini "lake.geojson: feature 'north'" "level 100.5 m is below the terrain everywhere" \
    "lowest terrain 101 m"

# an unknown level attribute: the message lists the layer's fields
case_file "$T/attr.ini" "[water:lake]" "polygons = lake.geojson" "level_attribute = wse"
bad_case attr.ini "lake.geojson: feature 'north'" "unknown vector attribute 'wse'" \
    "(fields: name, level)"

# a missing vector file
case_file "$T/missing.ini" "[water:lake]" "polygons = nowhere.geojson" "level = 105"
bad_case missing.ini "missing.ini:8: [water:lake] polygons: cannot open 'nowhere.geojson'"

# a missing dam file
case_file "$T/nodam.ini" "[water:lake]" "polygons = lake.geojson" "[dam:d]" "polygons = nodam.gpkg"
bad_case nodam.ini "nodam.ini:10: [dam:d] polygons: cannot open 'nodam.gpkg'"

# two bodies on one cell
geojson "$T/two.geojson" "\"name\":\"a\"|$(poly 1 4 2 5)" "\"name\":\"b\"|$(poly 3 6 2 5)"
case_file "$T/overlap.ini" "[water:lake]" "polygons = two.geojson" "level = 110"
bad_case overlap.ini "water body 'lake/b' overlaps water body 'lake/a'"

# a missing terrain file
checks=$((checks + 1))
run_extrude --terrain none.h5 good.ini
[ $rc -eq 1 ] || fail "missing terrain: exited $rc, expected 1"
grep -q "none.h5" "$T/out" || fail "missing terrain: message does not name none.h5: $(cat "$T/out")"
cmp -s "$T/scene.h5" "$T/scene.ref" || fail "missing terrain: scene.h5 changed"

# an unwritable output
checks=$((checks + 1))
run_extrude --output nodir/scene.h5 good.ini
[ $rc -eq 1 ] || fail "unwritable output: exited $rc, expected 1"
grep -q "nodir/scene.h5" "$T/out" || fail "unwritable output: message: $(cat "$T/out")"

finish extrude_bad_inputs
