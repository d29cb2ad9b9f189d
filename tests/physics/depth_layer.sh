#!/bin/bash
# Physics test: the flood grids' depth is the water present (the particle volume in the column
# over the cell area). A flat basin, 2 x 2 m of 0.1 m DEM cells walled by NODATA cells (the walls
# stand on the centres of the outer valid cells: 1.9 x 1.9 m = 3.61 m2 of water), holds a still
# layer 0.3 m deep at dx = 0.1 m (3 particle layers) and dx = 0.05 m (6 layers), 1 s, a grid
# series every 0.1 s, the terrain study's default numerics. Pass, over the cells at least 0.4 m
# from the walls: at the first step they read 0.3 m within 0.1 % (mean and RMS); at 1 s their mean
# reads the layer at rest, V / 3.61 m2 (V the particles' volume), within 3 %, and the RMS over
# them is within 10 %; at every series time the grid holds the particles' volume (sum of depth x
# cell area = sum of m/rho within 1e-5, float32 series). spate-particles leaves the rows within
# dx/2 of the walls empty, so the layer settles lower than 0.3 m (0.269 m and 0.277 m).
# Measured: 0.001 % and 0.000 % at the first step; at 1 s means -0.69 % and +0.56 %, RMS 5.8 % and
# 2.1 % (cells of dx and 2 dx: a cell as small as dx is as noisy as the particles' arrangement);
# balances 6.3e-9 and 2.7e-9. A third run releases a layer 0.3 m deep over the left 0.5 m of the
# basin at dx = 0.1 m; it spreads into a sheet thinner than dx (mean 0.06 m) and the grid must
# still hold the particles' volume at every series time (the top-particle rule read at least
# dx/2 = 0.05 m wherever one particle stood). Depths thinner than dx at rest, which no lattice can
# hold, are in tests/unit/test_flood.c (a scattered sheet reads dx/4 within 1 %).
set -u -o pipefail
source "$(dirname "$0")/common.bash"
X0=500000
Y0=5000000
# the DEM: 22 x 22 cells of 0.1 m, z = 0 inside, NODATA on the outer ring
{
    printf 'ncols 22\nnrows 22\nxllcorner %s\nyllcorner %s\ncellsize 0.1\nNODATA_value -9999\n' $X0 $Y0
    for r in $(seq 0 21); do
        line=
        for c in $(seq 0 21); do
            if [ "$r" = 0 ] || [ "$r" = 21 ] || [ "$c" = 0 ] || [ "$c" = 21 ]; then v=-9999; else v=0; fi
            line="$line $v"
        done
        echo "$line"
    done
} >"$T/basin.asc"
gdal_translate -q -a_srs EPSG:32632 "$T/basin.asc" "$T/basin.tif" || { echo "FAIL: gdal_translate"; exit 1; }
lake() { # lake FILE XMAX: the water polygon over the basin up to map x = XMAX
    cat >"$1" <<JSON
{"type": "FeatureCollection", "crs": {"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::32632"}},
 "features": [{"type": "Feature", "properties": {"level": 0.3},
  "geometry": {"type": "Polygon", "coordinates": [[[$X0, $Y0], [$2, $Y0], [$2, $((Y0 + 3))], [$X0, $((Y0 + 3))], [$X0, $Y0]]]}}]}
JSON
}
mk() { # mk DIR DX T_END LAKE_XMAX
    mkdir -p "$1"
    lake "$1/lake.geojson" "$4"
    cat >"$1/case.ini" <<INI
[domain]
dim = 3
dx = $2
[run]
t_end = $3
output_interval = 0.1
[terrain]
dem = $T/basin.tif
fill_distance = 0
[water:lake]
polygons = lake.geojson
INI
    (cd "$1" && "$ROOT/bin/spate-dem" --quiet case.ini && "$ROOT/bin/spate-extrude" --quiet case.ini &&
        "$ROOT/bin/spate-perimeter" --quiet --scene scene.h5 case.ini) || return 1
    run_case "$1"
}
fail=0
# Known gaps (the field-scale issue): the frontier guard puts particles back from behind the
# terrain's bed faces, 26 in the still layer at dx = 0.05 (4 per 1e5 particle-steps; none at
# 0.1) and 185 in the spreading sheet; the bounds are twice those, to catch a regression, not
# targets (a lab tank's walls need none). With [numerics] wall_reaction = 1 (off on a terrain by
# default: docs/architecture.md) all three need none.
declare -A max_refl=([0.1]=0 [0.05]=52)
for dx in 0.1 0.05; do
    MAX_REFLECTIONS=${max_refl[$dx]} mk "$T/still$dx" $dx 1 $((X0 + 3)) || { echo "FAIL: the run at dx = $dx failed"; exit 1; }
    echo "still layer 0.3 m at dx = $dx m:"
    "$ANALYZE" layer "$T/still$dx/run" --depth 0.3 --x0 $X0.5 --x1 $((X0 + 1)).7 --y0 $Y0.5 --y1 $((Y0 + 1)).7 \
        --area 3.61 --max-err 0.001 --max-mean 0.03 --max-rms 0.1 | sed 's/^/  /' || fail=1
done
MAX_REFLECTIONS=370 mk "$T/spread" 0.1 1.5 $X0.6 || { echo "FAIL: the spreading run failed"; exit 1; }
echo "layer released over the left quarter, dx = 0.1 m:"
"$ANALYZE" layer "$T/spread/run" | sed 's/^/  /' || fail=1
[ $fail = 0 ] && echo "depth_layer: pass"
exit $fail
