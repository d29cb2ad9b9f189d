# Shared set-up of the spate-extrude stage tests (tests/stage/extrude_*.sh); sourced, not run.
# Provides: $BIN and $DEM (absolute), tests/lib.bash ($T, fail, checks/fails counters, finish
# NAME), and helpers to write the 12 x 12 test DEM, GeoJSON rectangles, case files, to make
# terrain.h5 and to read datasets of scene.h5.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/../lib.bash"
need_bin BIN "${SPATE_EXTRUDE:-./bin/spate-extrude}"
need_bin DEM "${SPATE_DEM:-./bin/spate-dem}"
need_tools gdal_translate h5dump awk

# The test DEM: 12 x 12 cells of 10 m, lower-left corner (500000, 5000000) in EPSG:32632, so
# column c spans x 500000 + 10 c .. + 10 and row r (0 = north) y 5000120 - 10 r - 10 .. - 10 r.
# z(r, c) = 100 + c (a slope rising east), except where zfun (an awk expression of r and c,
# giving "" to keep the slope) says otherwise. Writes $T/dem.asc (the grid, read back by the
# tests' own sums) and $T/dem.tif.
make_dem() {
    local zfun=${1:-'""'}
    awk -v OFS=' ' 'BEGIN {
        print "ncols 12"; print "nrows 12"; print "xllcorner 500000"; print "yllcorner 5000000"
        print "cellsize 10"; print "NODATA_value -9999"
        for (r = 0; r < 12; r++) {
            line = ""
            for (c = 0; c < 12; c++) {
                z = '"$zfun"'
                if (z == "") z = 100 + c
                line = line (c ? " " : "") z
            }
            print line
        }
    }' >"$T/dem.asc"
    gdal_translate -q -a_srs EPSG:32632 "$T/dem.asc" "$T/dem.tif"
}

# grid_z R C: the elevation of cell (R, C) in $T/dem.asc
grid_z() {
    awk -v r="$1" -v c="$2" 'NR == 7 + r { print $(c + 1) }' "$T/dem.asc"
}

# rect C0 C1 R0 R1: the polygon ring covering the cell centres of columns C0..C1, rows R0..R1
# (its edges run 2 m outside those centres, well off every cell centre)
rect() {
    awk -v c0="$1" -v c1="$2" -v r0="$3" -v r1="$4" 'BEGIN {
        x0 = 500000 + 10 * c0 + 3; x1 = 500000 + 10 * c1 + 7
        y1 = 5000120 - 10 * r0 - 3; y0 = 5000120 - 10 * r1 - 7
        printf "[[%g,%g],[%g,%g],[%g,%g],[%g,%g],[%g,%g]]", x0, y0, x1, y0, x1, y1, x0, y1, x0, y0
    }'
}

# geojson FILE FEATURE...: a FeatureCollection in EPSG:32632; each FEATURE is
# 'PROPS|GEOMETRY_JSON', e.g. '"name":"north"|{"type":"Polygon","coordinates":[RING]}'
geojson() {
    local f=$1 sep=""
    shift
    {
        printf '{"type":"FeatureCollection","crs":{"type":"name","properties":{"name":"urn:ogc:def:crs:EPSG::32632"}},"features":['
        for feat in "$@"; do
            printf '%s{"type":"Feature","properties":{%s},"geometry":%s}' "$sep" "${feat%%|*}" "${feat#*|}"
            sep=,
        done
        printf ']}\n'
    } >"$f"
}

# poly C0 C1 R0 R1: a Polygon geometry of rect
poly() {
    printf '{"type":"Polygon","coordinates":[%s]}' "$(rect "$@")"
}

# case_file FILE SECTIONS...: a 3D case on dem.tif with the given extra lines
case_file() {
    local f=$1
    shift
    { printf '[domain]\ndim = 3\ndx = 10\n[run]\nt_end = 1\n[terrain]\ndem = dem.tif\n'
      printf '%s\n' "$@"; } >"$f"
}

# make_terrain CASE: spate-dem in $T -> $T/terrain.h5
make_terrain() {
    (cd "$T" && "$DEM" --quiet "$1" >"$T/dem.out" 2>&1) ||
        { echo "spate-dem failed: $(cat "$T/dem.out")"; exit 1; }
}

# run_extrude ARGS...: the stage in $T; output in $T/out, status in $rc
run_extrude() {
    (cd "$T" && "$BIN" "$@" >"$T/out" 2>&1)
    rc=$?
}

# within GOT WANT REL: |GOT - WANT| <= REL |WANT|
within() {
    awk -v g="$1" -v w="$2" -v e="$3" 'BEGIN { d = g - w; if (d < 0) d = -d; a = w < 0 ? -w : w
                                                exit !(g != "" && d <= e * a) }'
}
