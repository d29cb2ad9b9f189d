#!/bin/bash
# Physics test: a terrain run stopped part-way (--max-steps writes a checkpoint)
# and resumed with --restart ends like an uninterrupted run: the last snapshot bitwise, the flood
# grids (run/grids.h5: maxima, times, series) and the section hydrograph and gauges (CSV) equal.
# Every run file (snapshots, checkpoint, grids, monitors) keeps the study's CRS and origin.
# Case: the demo valley clipped to its upper 160 m, dx 4 m (about 300 particles), 6 s, one thread,
# a section 6 m below the dam (the coarse front is slow: it is 25 m below it at 6 s), two gauges; outflow on.
set -u
source "$(dirname "$0")/common.bash"
DEMO=$ROOT/data/demo
mk() {
    valley_case "$1" "352000 5085000 352160 5085160" <<INI
[run]
t_end = 6
output_interval = 1
checkpoint_interval = 1
[outputs]
monitor_interval = 0.25
points = $DEMO/gauges.geojson
[section:x160]
lines = $T/section.geojson
INI
    terrain_stages "$1"
}
cat >"$T/section.geojson" <<'JSON'
{"type": "FeatureCollection", "crs": {"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::32632"}},
 "features": [{"type": "Feature", "properties": {"name": "x160"},
  "geometry": {"type": "LineString", "coordinates": [[352110, 5085160], [352110, 5085000]]}}]}
JSON
mk "$T/a" && mk "$T/b" || { echo "FAIL: the front stages failed"; exit 1; }
(cd "$T/a" && "$SOLVE" --quiet --threads 1 case.ini) || { echo "FAIL: run a"; exit 1; }
steps=$(awk -F' = ' '$1 == "steps" {print $2}' "$T/a/run/summary.txt")
(cd "$T/b" && "$SOLVE" --quiet --threads 1 --max-steps $((steps / 2)) case.ini) || { echo "FAIL: run b, first half"; exit 1; }
[ -f "$T/b/run/summary.txt" ] && rm "$T/b/run/summary.txt"
(cd "$T/b" && "$SOLVE" --quiet --threads 1 --restart case.ini) || { echo "FAIL: run b, restart"; exit 1; }
fail=0

"$ANALYZE" same "$T/a/run" "$T/b/run" >/dev/null || { echo "FAIL: last snapshots differ"; fail=1; }
for d in max_depth max_q max_speed max_level arrival t_max_depth wet_duration series/depth series/qx series/time; do
    h5diff -q "$T/a/run/grids.h5" "$T/b/run/grids.h5" "/grids/$d" "/grids/$d" ||
        { echo "FAIL: grids.h5 /grids/$d differs"; fail=1; }
done
cmp -s "$T/a/run/sections.csv" "$T/b/run/sections.csv" || { echo "FAIL: sections.csv differs"; diff "$T/a/run/sections.csv" "$T/b/run/sections.csv" | head -5; fail=1; }
cmp -s "$T/a/run/monitors.csv" "$T/b/run/monitors.csv" || { echo "FAIL: monitors.csv differs"; fail=1; }
# the root attribute $2 of HDF5 file $1, as h5dump prints it (without the file line)
attr() { h5dump -a "$2" "$1" 2>&1 | tail -n +2; }
for run in a b; do
    for f in "$T/$run"/run/*.h5; do
        for a in origin crs_wkt; do
            [ "$(attr "$f" "$a")" = "$(attr "$T/$run/particles.h5" "$a")" ] ||
                { echo "FAIL: $run/run/$(basename "$f") /$a differs from particles.h5's"; attr "$f" "$a" | head -3; fail=1; }
        done
    done
done
attr "$T/a/particles.h5" origin | grep -q '352000' || { echo "FAIL: particles.h5 has no map origin"; fail=1; }
vol=$(tail -1 "$T/a/run/sections.csv" | cut -d, -f3)
awk -v v="$vol" 'BEGIN { exit !(v > 0) }' || { echo "FAIL: no water through the section ($vol m3)"; fail=1; }
echo "steps $steps, restarted at $((steps / 2)); section volume $vol m3"
[ $fail = 0 ] && echo "restart_terrain: pass"
exit $fail
