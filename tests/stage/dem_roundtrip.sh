#!/bin/bash
# spate-dem on a projected GeoTIFF: without reprojection or a cell change the grid, its
# geotransform and CRS are copied exactly; a clip box copies the cells under it (snapped outwards
# to whole cells); usage, --help, --quiet and --output. Run from the repository root.
. "$(dirname "$0")/dem_common.bash"

# --help and bad usage
check_help_and_usage --output --quiet --help

Z=("1.5 2.5 3.5 4.5" "5.25 6 7 8" "9 10 11 12" "13 14 15 16.75")
asc "$T/a.asc" 4 4 500000 5000000 10 "${Z[@]}"
tif "$T/a.asc" "$T/dem.tif" EPSG:32632
case_file "$T/case.ini" "dem = dem.tif"

checks=$((checks + 1))
run_dem "$T" case.ini
[ $rc -eq 0 ] || fail "good case exited $rc: $(cat "$T/out")"
grep -q "4 x 4 cells of 10 m, WGS 84 / UTM zone 32N" "$T/out" || fail "summary: $(cat "$T/out")"
got=$(values "$T/terrain.h5" /terrain/z | tr '\n' ' ')
want="1.5 2.5 3.5 4.5 5.25 6 7 8 9 10 11 12 13 14 15 16.75 "
[ "$got" = "$want" ] || fail "z: got '$got', want '$want'"
got=$(values "$T/terrain.h5" /terrain/geotransform -a | tr '\n' ' ')
[ "$got" = "500000 10 0 5000040 0 -10 " ] || fail "geotransform: got '$got'"
got=$(values "$T/terrain.h5" /origin -a | tr '\n' ' ')
[ "$got" = "500000 5000000 0 " ] || fail "origin: got '$got'"
attr_str "$T/terrain.h5" /crs_wkt | grep -q 'UTM zone 32N' || fail "crs_wkt lacks UTM zone 32N"
attr_str "$T/terrain.h5" /terrain/source_crs_wkt | grep -q 'UTM zone 32N' ||
    fail "source_crs_wkt lacks UTM zone 32N"
attr_str "$T/terrain.h5" /spate_kind | grep -qx terrain || fail "spate_kind is not terrain"
h5dump -a /inputs "$T/terrain.h5" | grep -q 'dem sha=' || fail "inputs lack the dem line"
h5dump -a /inputs "$T/terrain.h5" | grep -q 'case sha=' || fail "inputs lack the case line"
[ "$(values "$T/terrain.h5" /terrain/nodata_left -a)" = 0 ] || fail "nodata_left not 0"
ls "$T"/*.tmp >/dev/null 2>&1 && fail "tmp file left"

# the same CRS named explicitly, a clip inside the DEM and a case origin: still an exact copy
checks=$((checks + 1))
case_file "$T/clip.ini" "dem = dem.tif" "crs = EPSG:32632" "clip = 500012 5000001 500029 5000030" \
    "origin = 500000 5000000 100"
run_dem "$T" --quiet --output clip.h5 clip.ini
[ $rc -eq 0 ] || fail "clip case exited $rc: $(cat "$T/out")"
[ -s "$T/out" ] && fail "--quiet printed: $(cat "$T/out")"
got=$(values "$T/clip.h5" /terrain/z | tr '\n' ' ')
[ "$got" = "6 7 10 11 14 15 " ] || fail "clipped z: got '$got'"
got=$(values "$T/clip.h5" /terrain/geotransform -a | tr '\n' ' ')
[ "$got" = "500010 10 0 5000030 0 -10 " ] || fail "clipped geotransform: got '$got'"
got=$(values "$T/clip.h5" /origin -a | tr '\n' ' ')
[ "$got" = "500000 5000000 100 " ] || fail "case origin: got '$got'"

# an ESRI ASCII grid read directly (CRS from its .prj) gives the same grid
checks=$((checks + 1))
gdalsrsinfo -o wkt1 EPSG:32632 2>/dev/null | sed '/^$/d' >"$T/a.prj"
case_file "$T/asc.ini" "dem = a.asc"
run_dem "$T" --output asc.h5 asc.ini
[ $rc -eq 0 ] || fail "asc case exited $rc: $(cat "$T/out")"
[ "$(values "$T/asc.h5" /terrain/z | tr '\n' ' ')" = "$want" ] || fail "asc z differs"

# a local (engineering) CRS in metres is kept as it is (no warp), and a study area in a local
# CRS of another name and datum is taken to be in the same frame
checks=$((checks + 1))
tif "$T/a.asc" "$T/local.tif" 'LOCAL_CS["Lab grid",UNIT["metre",1],AXIS["x",EAST],AXIS["y",NORTH]]'
cat >"$T/area.geojson" <<'JSON'
{"type":"FeatureCollection",
"crs":{"type":"name","properties":{"name":"LOCAL_CS[\"Lab grid (m)\",LOCAL_DATUM[\"lab\",0],UNIT[\"metre\",1],AXIS[\"x\",EAST],AXIS[\"y\",NORTH]]"}},
"features":[{"type":"Feature","properties":{},"geometry":{"type":"Polygon",
"coordinates":[[[500000,5000000],[500040,5000000],[500040,5000020],[500000,5000020],[500000,5000000]]]}}]}
JSON
case_file "$T/local.ini" "dem = local.tif" "study_area = area.geojson"
run_dem "$T" --output local.h5 local.ini
[ $rc -eq 0 ] || fail "local CRS exited $rc: $(cat "$T/out")"
grep -q "cells of 10 m, Lab grid," "$T/out" || fail "local CRS summary: $(cat "$T/out")"
got=$(values "$T/local.h5" /terrain/z | tr '\n' ' ')
[ "$got" = "nan nan nan nan nan nan nan nan 9 10 11 12 13 14 15 16.75 " ] || fail "local CRS z: '$got'"

finish dem_roundtrip
