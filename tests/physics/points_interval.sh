#!/bin/bash
# Physics test: spate-points reads the monitor series the solver samples while it runs, so its
# arrival times and maxima do not depend on the snapshot interval. The demo valley clipped to its
# upper 200 m, dx 4 m, 10 s, one thread, gauge G1 (80 m below the dam) and a point 20 m further
# down, monitor_interval 0.2 s; run twice, with output_interval 5 s and 0.5 s. Pass: both points
# are reached; their arrival times (the threshold's crossing, interpolated between samples) agree
# within a quarter of the monitor interval (0.05 s) between the runs and are not quantised to the
# snapshots (an arrival read from the 5 s snapshots could only be 5 or 10 s); in each run a
# point's maximum depth is within 10 % of the every-step maximum of its grid column
# (run/grids.h5), which no snapshot interval touches either (the samples, 0.2 s apart, can miss a
# sharp peak by a few %). The two runs are not identical (the
# steps shortened to land on the output times change the step sequence), so their maxima are
# printed, not compared: a peak in one cell of dx is sensitive to it. Measured: arrivals 6.016 /
# 6.013 s and 8.457 / 8.481 s; maxima 2.6 / 3.6 % (G1) and 4.8 / 1.2 % (P150) below their columns'.
set -u
source "$(dirname "$0")/common.bash"
cat >"$T/points.geojson" <<'JSON'
{"type": "FeatureCollection", "crs": {"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::32632"}},
 "features": [
  {"type": "Feature", "properties": {"id": "G1"}, "geometry": {"type": "Point", "coordinates": [352130, 5085080]}},
  {"type": "Feature", "properties": {"id": "P150"}, "geometry": {"type": "Point", "coordinates": [352150, 5085080]}}]}
JSON
mk() { # mk DIR OUTPUT_INTERVAL
    valley_case "$1" "352000 5085000 352200 5085160" <<INI
[run]
t_end = 10
output_interval = $2
[outputs]
monitor_interval = 0.2
points = $T/points.geojson
INI
    terrain_stages "$1" && (cd "$1" && "$SOLVE" --quiet --threads 1 case.ini &&
        "$ROOT/bin/spate-points" --quiet --points "$T/points.geojson" --output points.csv)
}
mk "$T/coarse" 5 && mk "$T/fine" 0.5 || { echo "FAIL: a run failed"; exit 1; }
for r in coarse fine; do echo "output_interval $([ $r = coarse ] && echo 5 || echo 0.5) s:"; grep -v '^#' "$T/$r/points.csv"; done
# the every-step maximum depth of the grid column holding map point (X, Y) in run DIR
grid_max() {
    local c=$(( ($2 - 352000) / 4 )) r=$(( (5085160 - $3) / 4 ))
    h5dump -m "%.9g" -d "/grids/max_depth[$r,$c;;1,1]" -y -w 0 "$1/run/grids.h5" | sed -n '/DATA {/,/}/p' |
        tr -c '0-9.e+\n-' ' ' | awk '{for (i = 1; i <= NF; i++) print $i}' | tail -1
}
fail=0
for r in coarse fine; do
    for pt in "G1 352130 5085080" "P150 352150 5085080"; do
        set -- $pt
        g=$(grid_max "$T/$r" "$2" "$3")
        m=$(awk -F, -v id="$1" '$1 == id {print $7}' "$T/$r/points.csv")
        awk -v r="$r" -v id="$1" -v g="$g" -v m="$m" 'BEGIN {
            e = (m - g) / g; if (e < 0) e = -e
            printf "%s, %s: maximum depth %.3f m, its grid column %.3f m (%.2f %%)\n", r, id, m, g, 100 * e
            exit !(g > 0 && e <= 0.10) }' || { echo "FAIL: the point's maximum is not its column's"; fail=1; }
    done
done
join -t, <(grep -v '^#' "$T/coarse/points.csv" | tail -n +2 | sort) <(grep -v '^#' "$T/fine/points.csv" | tail -n +2 | sort) |
    awk -F, -v fail=$fail '{
        a = $5; b = $12; n++
        if (a == "" || b == "") { printf "FAIL: %s not reached (arrival %s s, %s s)\n", $1, a, b; fail = 1; next }
        e = a - b; if (e < 0) e = -e
        printf "%s: arrival %.3f s and %.3f s (difference %.3f s); maximum depth %.3f m and %.3f m\n", $1, a, b, e, $7, $14
        if (e > 0.05) { print "FAIL: the arrival depends on output_interval"; fail = 1 }
        if (a - 5 * int(a / 5 + 0.5) == 0) { print "FAIL: the arrival is a snapshot time"; fail = 1 }
    } END { if (n != 2) { print "FAIL: expected 2 points"; fail = 1 }
            print "points_interval: " (fail ? "FAIL" : "pass"); exit fail }'
