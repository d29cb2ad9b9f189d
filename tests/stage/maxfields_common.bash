# Shared set-up of the spate-maxfields stage tests (sourced, not run): the stage binary, a scratch
# folder $T (kept with KEEP=1), the grids helper $MK compiled from maxfields_mkgrids.c against
# build/libspate.a, and the fail/val helpers. Run from anywhere; the scripts cd to the repository.
set -u
cd "$(dirname "${BASH_SOURCE[0]}")/../.." || exit 1

source tests/lib.bash
need_bin BIN "${SPATE_MAXFIELDS:-./bin/spate-maxfields}"
need_tools gdalinfo gdallocationinfo gdal_translate pkg-config
MK=$T/mkgrids
build_helper tests/stage/maxfields_mkgrids.c "$MK"

# val FILE COL ROW: the raster value of pixel (COL, ROW), from gdallocationinfo
val() { gdallocationinfo -valonly "$1" "$2" "$3" 2>&1; }

# cval FILE COL ROW: the same from a cached gdal_translate -of XYZ of FILE (one GDAL start per
# raster instead of one per value); call uncache after rewriting rasters
cval() {
    local key
    key=$T/cache/$(printf '%s' "$1" | tr '/' '_').xyz
    if [ ! -f "$key" ]; then
        mkdir -p "$T/cache"
        gdal_translate -q -of XYZ "$1" "$key" 2>/dev/null || { echo "unreadable"; return; }
    fi
    awk -v n=$(($3 * 6 + $2 + 1)) 'NR == n { print $3; exit }' "$key" # the helper's 6 columns
}
uncache() { rm -rf "$T/cache"; }

# near A B [TOL]: |A - B| <= TOL (default 1e-5)
near() { awk -v a="$1" -v b="$2" -v t="${3:-1e-5}" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= t) }'; }
