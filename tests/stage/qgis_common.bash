# Shared set-up of the spate-qgis stage tests (sourced by tests/stage/qgis_*.sh, run from
# anywhere; the scripts cd to the repository root). Makes $T (removed on exit unless KEEP=1)
# and there, from the grids of tests/stage/maxfields_mkgrids.c (6 x 4 cells of 10 m, EPSG:32632,
# 3 series times):
#   $T/study/maps/        spate-maxfields' rasters (--times 20, terrain.tif among them)
#   $T/study/damage.gpkg  spate-damage's layers of the same grids: buildings B1 on cell B (row 2,
#                         col 3; max depth 1.5 m), B2 on a dry cell (row 3, col 5); substation S1
#                         on cell A (row 1, col 1)
# and offers:
#   run_qgis ARGS...      runs the stage in $T/study; output in $T/out, exit status in $rc
#   xp FILE XPATH         xmllint's string value of XPATH in FILE
#   stat_of FILE KEY      GDAL's statistic KEY (STATISTICS_MINIMUM, _MAXIMUM) of raster FILE,
#                         computed by gdalinfo -stats on a copy (no side-car file in maps/)
#   near A B              |A - B| <= 1e-6 (1 + |B|)
#   snapshot DIR          path, size and md5 of every file under DIR (to see that nothing changed)
#   expect_in FILE TEXT...  each TEXT appears in FILE
#   fail, checks, finish  (tests/lib.bash)
set -u
cd "$(dirname "${BASH_SOURCE[0]}")/../.." || exit 1
source tests/lib.bash
need_bin BIN "${SPATE_QGIS:-./bin/spate-qgis}"
need_bin MAXFIELDS ./bin/spate-maxfields
need_bin DAMAGE ./bin/spate-damage
need_tools xmllint gdalinfo gdal_translate gdalwarp ogrinfo pkg-config
build_helper tests/stage/maxfields_mkgrids.c "$T/mkgrids"

S=$T/study
mkdir -p "$S"
"$T/mkgrids" "$S/grids.h5" || { echo "qgis: the grids helper failed"; exit 1; }
"$MAXFIELDS" -q --grids "$S/grids.h5" --outdir "$S/maps" --times 20 ||
    { echo "qgis: spate-maxfields failed"; exit 1; }
[ -f "$S/maps/terrain.tif" ] || { echo "qgis: spate-maxfields wrote no terrain.tif"; exit 1; }

# rect NAME PROPS X0 Y0 X1 Y1: a GeoJSON feature, a rectangle in EPSG:32632
rect() {
    printf '{"type": "Feature", "properties": {"name": "%s", %s}, "geometry": {"type": "Polygon", ' "$1" "$2"
    printf '"coordinates": [[[%s, %s], [%s, %s], [%s, %s], [%s, %s], [%s, %s]]]}}' \
        "$3" "$4" "$5" "$4" "$5" "$6" "$3" "$6" "$3" "$4"
}
layer_file() { # layer_file FILE FEATURE...
    local f=$1 sep=""
    shift
    {
        printf '{"type": "FeatureCollection", "crs": {"type": "name", "properties": '
        printf '{"name": "urn:ogc:def:crs:EPSG::32632"}}, "features": [\n'
        for x in "$@"; do printf '%s%s' "$sep" "$x"; sep=$',\n'; done
        printf '\n]}\n'
    } >"$f"
}
layer_file "$S/blds.geojson" "$(rect B1 '"class": "residential"' 500030 5000010 500040 5000020)" \
    "$(rect B2 '"class": "residential"' 500050 5000000 500060 5000010)"
layer_file "$S/subs.geojson" "$(rect S1 '"type": "HV"' 500010 5000020 500020 5000030)"
printf '[domain]\ndim = 3\ndx = 1\n\n[run]\nt_end = 30\n\n[terrain]\ndem = dem.tif\n\n[damage]\n%s\n%s\n' \
    "buildings = blds.geojson" "substations = subs.geojson" >"$S/case.ini"
(cd "$S" && "$DAMAGE" -q --grids grids.h5 --outdir dmg case.ini && mv dmg/assets.gpkg damage.gpkg &&
    rm -rf dmg) || { echo "qgis: spate-damage failed"; exit 1; }

run_qgis() {
    (cd "$S" && "$BIN" "$@" >"$T/out" 2>&1)
    rc=$?
}

xp() { xmllint --xpath "string($2)" "$1" 2>/dev/null; }

stat_of() {
    local copy=$T/statcopy
    rm -rf "$copy" && mkdir -p "$copy" && cp "$1" "$copy/r.tif"
    gdalinfo -stats "$copy/r.tif" 2>/dev/null | sed -n "s/^ *$2=//p" | head -1
}

near() { awk -v a="$1" -v b="$2" 'BEGIN { d = a - b; if (d < 0) d = -d; m = b < 0 ? -b : b
    exit !(a != "" && d <= 1e-6 * (1 + m)) }'; }

snapshot() { (cd "$1" && find . -type f | sort | xargs -r md5sum); }

expect_in() {
    local file=$1
    shift
    for want in "$@"; do
        grep -qF -- "$want" "$file" || fail "$(basename "$file") lacks '$want': $(head -c 1500 "$file")"
    done
}
