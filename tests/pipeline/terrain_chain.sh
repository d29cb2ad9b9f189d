#!/bin/bash
# Pipeline test: the whole georeferenced chain on the demo valley (data/demo: 80 x 40
# cells of 4 m, UTM 32N) clipped to its upper 200 m, coarse (dx 3 m): spate-dem, spate-extrude,
# spate-perimeter, spate-particles, spate-solve, then spate-points (on the case's monitor points). The reservoir empties down
# the valley and out of the clipped study area's open downstream edge.
# Pass: every stage runs once; a second make runs nothing; a new t_end reruns only the solver;
# a new reservoir level reruns extrude and everything after it but not dem; water volume is
# conserved (sum of m/rho0 at t = 0 = in the domain at the end + outflow, relative 1e-9) and
# some water left; the flood reaches the downstream point later than the upstream one; the
# GeoTIFFs of spate-maxfields carry the terrain's CRS and grid and agree with run/grids.h5; the
# QGIS project of spate-qgis is written beside them with relative sources.
set -u
source "$(dirname "$0")/../lib.bash"
cd "$T" || exit 1
cp "$ROOT"/data/demo/valley.tif "$ROOT"/data/demo/reservoir.geojson "$ROOT"/data/demo/dam.geojson .
cat > points.geojson <<'JSON'
{"type": "FeatureCollection", "crs": {"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::32632"}},
 "features": [
  {"type": "Feature", "properties": {"id": "upstream"}, "geometry": {"type": "Point", "coordinates": [352130, 5085080]}},
  {"type": "Feature", "properties": {"id": "downstream"}, "geometry": {"type": "Point", "coordinates": [352170, 5085080]}}]}
JSON
cat > Makefile <<MK
SPATE   := $ROOT
DEM     := valley.tif
VECTORS := reservoir.geojson dam.geojson
include \$(SPATE)/pipelines/rules.mk
MK
cat > case.ini <<'CASE'
[domain]
dim = 3
dx = 3
[run]
t_end = 12
output_interval = 1
[terrain]
dem = valley.tif
clip = 352000 5085000 352200 5085160
[water:reservoir]
polygons = reservoir.geojson
[dam:dam]
polygons = dam.geojson
[outputs]
points = points.geojson
CASE
fail=0
ran() { grep -c "bin/spate-$1 " make.log; }
check() { # check WHAT "dem extrude perimeter particles solve"
    local got="$(ran dem) $(ran extrude) $(ran perimeter) $(ran particles) $(ran solve)"
    if [ "$got" != "$2" ]; then
        echo "FAIL $1: stages dem extrude perimeter particles solve ran $got times (want $2)"
        tail -20 make.log
        fail=1
    else
        echo "ok   $1"
    fi
}
make > make.log 2>&1 || { echo "FAIL: the chain failed"; cat make.log; exit 1; }
check "first make runs every stage" "1 1 1 1 1"
make > make.log 2>&1
check "second make runs nothing" "0 0 0 0 0"
sed -i 's/^t_end = 12/t_end = 12.5/' case.ini
make > make.log 2>&1
check "a new t_end reruns the solver only" "0 0 0 0 1"
sed -i 's|^polygons = reservoir.geojson|polygons = reservoir.geojson\nlevel = 120.5|' case.ini
make > make.log 2>&1
check "a new level reruns extrude and after" "0 1 1 1 1"
grep -q "volume" make.log || { echo "FAIL: extrude printed no volume"; fail=1; }

source "$ROOT/tests/volume.bash"
v0=$(sum_mass run/snap_00000.h5)
v1=$(sum_mass "$(ls run/snap_*.h5 | tail -1)")
out=$(awk -F' = ' '$1 == "outflow_volume_m3" {print $2}' run/summary.txt)
echo "water: $v0 m3 at t = 0, $v1 m3 in the domain at the end, $out m3 out"
awk -v a="$v0" -v b="$v1" -v o="$out" 'BEGIN { e = (a - b - o) / a; if (e < 0) e = -e;
    if (!(o > 0)) { print "FAIL: no water left the study area"; exit 1 }
    if (e > 1e-9) { printf "FAIL: volume in != in + out: relative %.3g\n", e; exit 1 } }' || fail=1

"$ROOT"/bin/spate-points --points points.geojson --run run --output points.csv ||
    { echo "FAIL: spate-points"; fail=1; }
cat points.csv
awk -F, '$1 == "upstream" {u = $5} $1 == "downstream" {d = $5}
    END { if (u == "" || d == "" || !(d + 0 > u + 0)) { print "FAIL: arrival upstream " u " s, downstream " d " s"; exit 1 } }' points.csv || fail=1
# the flood maps: CRS, grid, and values equal to grids.h5 (float32 rounding) at the gauge cells
make maxfields > make.log 2>&1 || { echo "FAIL: make maxfields"; cat make.log; fail=1; }
gdalinfo maxfields/max_depth.tif > info.txt 2>&1
grep -q 'UTM zone 32N' info.txt && grep -q 'Origin = (352000.000000000000000,5085160.000000000000000)' info.txt &&
    grep -q 'Pixel Size = (4.000000000000000,-4.000000000000000)' info.txt && grep -q 'NoData Value=-9999' info.txt ||
    { echo "FAIL: max_depth.tif: wrong CRS, grid or nodata"; cat info.txt; fail=1; }
for pt in "352130 5085080" "352170 5085080"; do
    set -- $pt
    c=$(( ($1 - 352000) / 4 )); r=$(( (5085160 - $2) / 4 ))
    tif=$(gdallocationinfo -valonly -geoloc maxfields/max_depth.tif $1 $2)
    h5=$(h5dump -m "%.9g" -d "/grids/max_depth[$r,$c;;1,1]" -y -w 0 run/grids.h5 | sed -n '/DATA {/,/}/p' | tr -c '0-9.e+\n-' ' ' | awk '{for (i = 1; i <= NF; i++) print $i}' | tail -1)
    awk -v a="$tif" -v b="$h5" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(b > 0 && d <= 1e-5 * b) }' ||
        { echo "FAIL: max_depth at $1 $2 (row $r col $c): GeoTIFF $tif, grids.h5 $h5"; fail=1; }
    echo "max depth at $1 $2: $tif m (grids.h5 $h5)"
done
# the QGIS project that `make` wrote with the maps (spate-qgis): well-formed, sources relative
if [ -s study.qgs ] && xmllint --noout study.qgs maxfields/max_depth.qml 2>xml.log &&
    grep -q '<datasource>./maxfields/max_depth.tif</datasource>' study.qgs; then
    echo "study.qgs: $(grep -c '<maplayer' study.qgs) layers"
else
    echo "FAIL: study.qgs missing, not well-formed or without ./maxfields/max_depth.tif: $(cat xml.log)"
    fail=1
fi
[ $fail = 0 ] && echo "terrain chain: pass"
exit $fail
