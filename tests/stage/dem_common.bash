# Shared set-up of the spate-dem stage tests (tests/stage/dem_*.sh); sourced, not run.
# Provides: $BIN (absolute), tests/lib.bash ($T, fail, checks/fails counters, finish NAME), and
# helpers to write grids and case files and to read terrain.h5 values.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/../lib.bash"
need_bin BIN "${SPATE_DEM:-./bin/spate-dem}"
need_tools gdal_translate h5dump

# asc FILE NCOLS NROWS XLL YLL CELL ROWS...: an ESRI ASCII grid, one string per row (north first)
asc() {
    local f=$1 nc=$2 nr=$3 x=$4 y=$5 c=$6
    shift 6
    { printf 'ncols %s\nnrows %s\nxllcorner %s\nyllcorner %s\ncellsize %s\nNODATA_value -9999\n' \
        "$nc" "$nr" "$x" "$y" "$c"; [ $# -gt 0 ] && printf '%s\n' "$@"; } >"$f"
}

# tif ASC TIF SRS: GeoTIFF with the given CRS ("" = none)
tif() {
    if [ -n "$3" ]; then gdal_translate -q -a_srs "$3" "$1" "$2"
    else gdal_translate -q "$1" "$2"; fi
}

# case_file FILE [terrain keys...]: a minimal 3D case with a [terrain] section
case_file() {
    local f=$1
    shift
    { printf '[domain]\ndim = 3\ndx = 10\n[run]\nt_end = 1\n[terrain]\n'; printf '%s\n' "$@"; } >"$f"
}

# attr_str FILE ATTR: a string attribute
attr_str() {
    h5dump -a "$2" "$1" 2>/dev/null | sed -n 's/^ *(0): "\(.*\)"$/\1/p'
}

# run_dem DIR CASE: runs the stage in DIR; output in $T/out, status in $rc
run_dem() {
    (cd "$1" && "$BIN" "${@:2}" >"$T/out" 2>&1)
    rc=$?
}

# rects FILE EPSG FEATURE...: a GeoJSON FeatureCollection of rectangles in EPSG:<EPSG>; each
# FEATURE is 'PROPS|x0 y0 x1 y1', e.g. '"name":"a","manning":0.02|500000 5000000 500020 5000040'
rects() {
    local f=$1 epsg=$2 sep=""
    shift 2
    {
        printf '{"type":"FeatureCollection","crs":{"type":"name","properties":{"name":"urn:ogc:def:crs:EPSG::%s"}},"features":[' "$epsg"
        for feat in "$@"; do
            set -- ${feat#*|}
            printf '%s{"type":"Feature","properties":{%s},"geometry":{"type":"Polygon","coordinates":[[[%s,%s],[%s,%s],[%s,%s],[%s,%s],[%s,%s]]]}}' \
                "$sep" "${feat%%|*}" "$1" "$2" "$3" "$2" "$3" "$4" "$1" "$4" "$1" "$2"
            sep=,
        done
        printf ']}\n'
    } >"$f"
}

# same_values GOT WANT: two lists of numbers (one per line, "nan" for NaN) agree to 1e-9
same_values() {
    paste "$1" "$2" | awk 'NF != 2 { bad++ }
        NF == 2 { g = tolower($1); w = tolower($2)
                  if (w ~ /nan/) { if (g !~ /nan/) bad++ }
                  else if (g ~ /nan/ || g - w > 1e-9 || w - g > 1e-9) bad++ }
        END { exit bad > 0 }'
}

# reference_terrain: the 4 x 4 DEM $T/a.asc (z = 1 .. 16, 10 m cells, corner 500000 5000000) as
# $T/dem.tif (EPSG:32632), the case $T/good.ini reading it, and its terrain.h5, copied to
# $T/terrain.ref for dem_fails (a failure if the good case fails).
reference_terrain() {
    asc "$T/a.asc" 4 4 500000 5000000 10 "1 2 3 4" "5 6 7 8" "9 10 11 12" "13 14 15 16"
    tif "$T/a.asc" "$T/dem.tif" EPSG:32632
    case_file "$T/good.ini" "dem = dem.tif"
    run_dem "$T" good.ini
    [ $rc -eq 0 ] || fail "good case exited $rc: $(cat "$T/out")"
    cp "$T/terrain.h5" "$T/terrain.ref"
}

# dem_fails NAME EXPECT...: one check: the stage on $T/NAME.ini exits 1 with an error holding
# every EXPECT, no raw GDAL error, terrain.h5 unchanged (against reference_terrain's copy) and no
# tmp file left.
dem_fails() {
    local name=$1 want
    shift
    checks=$((checks + 1))
    run_dem "$T" "$name.ini"
    [ $rc -eq 1 ] || fail "$name: exit $rc, expected 1: $(cat "$T/out")"
    grep -q "error" "$T/out" || fail "$name: no error message: $(cat "$T/out")"
    for want; do
        grep -qF -- "$want" "$T/out" || fail "$name: message lacks '$want': $(cat "$T/out")"
    done
    grep -q "^ERROR [0-9]" "$T/out" && fail "$name: raw GDAL error on the output: $(cat "$T/out")"
    cmp -s "$T/terrain.h5" "$T/terrain.ref" || fail "$name: terrain.h5 changed"
    ls "$T"/*.tmp >/dev/null 2>&1 && fail "$name: tmp file left"
}
