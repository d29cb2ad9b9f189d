#!/bin/bash
# Physics test: inlets and outlets ([inlet:NAME], [outlet:NAME]; stages/solve/inout.c).
# Flume: a horizontal 2D bed from x = 0 to 0.7 m with a wall at x = 0 (0.3 m high), dx = 0.01 m;
# the inlet is the wall's section 0 <= y <= 0.3 with level 0.1 m (10 wet lattice points), the
# outlet the section x = 0.6 m (free outflow over the bed's end).
# 1. Steady inflow, velocity = 0.5 m/s (q = 0.0501 m2/s), from a layer 0.06 m deep, 6 s: the
#    outlet's mean discharge over t = 4-6 s (after the spin-up) is within 2 % of the inlet's
#    (measured +0.70 %), and the volume balance initial + entered - left - in the domain holds
#    to 1e-12 of the volume in every row of run/flow.csv. The water is not crowded: in every
#    0.1 m of the flume the particles' volume is within 15 % of the depth (top particle + dx/2)
#    times 0.1 m (measured at most 0.97; 1.5-1.75 when the wall behind the inlet stayed at rest).
# 1b. The same with a fixed-level outlet (level = 0.08 m), 5 s: the water's top over
#    0.2 <= x < 0.6 m is within 5 mm of the level (measured 0.078-0.080 m; 0.058-0.063 m with
#    the free outlet); stopped by --max-steps 5000 and resumed, it ends bitwise like the
#    uninterrupted run (the buffer's velocities are checkpoint state).
# 2. A triangular hydrograph (CSV: Q 0 at t = 0, 0.06 m2/s at 1 s, 0 at 2 s) into a nearly dry
#    flume, 4 s: the outlet's hydrograph (averaged over 4 rows of 0.05 s) peaks lower and later
#    than the inlet's (measured 0.0435 m2/s at 1.55 s), the balance holds to 1e-12 in every row and
#    in summary.txt, the volume entered is int Q dt = 0.06 m2 less at most one layer, and the
#    particle ids are unique.
# 3. The hydrograph run stopped by --max-steps 2000 and resumed with --restart ends bitwise like
#    the uninterrupted run 2, with the same run/flow.csv; so does the same run on 2 threads.
# 4. 3D: a channel 0.1 m wide (dx 0.02 m), a rectangular inlet 0.1 x 0.06 m at 0.4 m/s and an
#    outlet at x = 0.3 m, 3 s: outlet within 3 % of the inlet over t = 2-3 s (measured 0.000 %),
#    balance to 1e-12.
set -u
source "$(dirname "$0")/common.bash"

flume_case() { # DIR LAW T_END BLOCK [OUTLET_KEYS]
    mkdir -p "$1"
    cat >"$1/case.ini" <<INI
[domain]
dim = 2
dx = 0.01
outflow = yes
[run]
t_end = $3
output_interval = 1
flow_interval = 0.05
[wall:bed]
polyline = 0 0.3  0 0  0.7 0
[block:water]
box = $4
[inlet:up]
section = 0 0 0 0.3
level = 0.1
$2
[outlet:down]
section = 0.6 0 0.6 0.3
${5:-}
INI
}

# the last snapshot's water per 0.1 m of the flume from x = X0 to 0.6: "x0 top volume" lines, top
# the highest particle's y + dx/2 (m), volume the particles' count times dx^2 (m2)
columns() {
    local last
    last=$(ls "$1"/run/snap_*.h5 | tail -1)
    for f in x y; do
        h5dump -m "%.9g" -d /particles/$f -y -w 0 "$last" | sed -n '/DATA {/,/}/p' |
            tr -c '0-9.e+\n-' ' ' | tr ' ' '\n' | grep -E '[0-9]' >"$1/$f.txt"
    done
    paste "$1/x.txt" "$1/y.txt" | awk -v x0="$2" '$1 >= x0 && $1 < 0.6 { b = int(($1 - x0) / 0.1)
        if (!(b in top) || $2 > top[b]) top[b] = $2; n[b]++ }
        END { for (b in n) printf "%.2f %.4f %.6f\n", x0 + 0.1 * b, top[b] + 0.005, n[b] * 1e-4 }' |
        sort -g
}

# summary.txt's key
summary() { awk -F' = ' -v k="$2" '$1 == k {print $2}' "$1/run/summary.txt"; }

fail=0
d=$T/steady
flume_case "$d" "velocity = 0.5" 6 "0 0 0.6 0.06"
run_case "$d" --threads 1 || { echo "FAIL: the steady run failed"; exit 1; }
"$ANALYZE" flow "$d/run" --inlet up --outlet down --from 4 --max-err 0.02 --max-balance 1e-12 ||
    fail=1
columns "$d" 0 | awk '{ r = $3 / (0.1 * $2); printf "x %s: top %s m, particles %.4f m2, ratio %.3f\n", $1, $2, $3, r
    if (r > m) m = r } END { if (!(m <= 1.15)) { print "FAIL: the water is crowded"; exit 1 } }' || fail=1

d=$T/level
flume_case "$d" "velocity = 0.5" 5 "0 0 0.6 0.06" "level = 0.08"
# no wall reflection (run_case's default bound): without the elastic wall reaction the guard put
# back 7 particles next to the fixed-level outlet
run_case "$d" --threads 1 || { echo "FAIL: the fixed-level run failed"; exit 1; }
"$ANALYZE" flow "$d/run" --inlet up --outlet down --max-balance 1e-12 || fail=1
columns "$d" 0.2 | awk '{ printf "x %s: top %s m (level 0.08)\n", $1, $2
    if ($2 < 0.075 || $2 > 0.085) bad = 1 } END { if (bad) { print "FAIL: the level is not held"; exit 1 } }' ||
    fail=1
b=$T/level_restart
mkdir -p "$b"
cp "$d/case.ini" "$d/particles.h5" "$d/boundary.h5" "$b/"
(cd "$b" && "$SOLVE" --quiet --threads 1 --max-steps 5000 case.ini &&
    "$SOLVE" --quiet --threads 1 --restart case.ini) || { echo "FAIL: the restarted run failed"; exit 1; }
"$ANALYZE" same "$d/run" "$b/run" >/dev/null || { echo "FAIL: the fixed-level restart differs"; fail=1; }

d=$T/hydro
flume_case "$d" "discharge = tri.csv" 4 "0 0 0.05 0.02"
printf '# a triangular hydrograph\nt,Q\n0,0\n1,0.06\n2,0\n' >"$d/tri.csv"
# no wall reflection: without the elastic wall reaction 20 particles were put back in the
# hydrograph run (its inlet emits into a shallow flume)
run_case "$d" --threads 1 || { echo "FAIL: the hydrograph run failed"; exit 1; }
"$ANALYZE" flow "$d/run" --inlet up --outlet down --attenuated 1 --max-balance 1e-12 || fail=1
awk -v e="$(summary "$d" volume_entered_m3)" -v b="$(summary "$d" volume_balance_m3)" \
    -v i="$(summary "$d" volume_initial_m3)" 'BEGIN {
    printf "entered %.6g m2 of 0.06, balance %.3g m2\n", e, b
    if (!(e <= 0.06 && e > 0.06 - 10 * 0.01 * 0.01 * 1.01)) { print "FAIL: volume entered"; exit 1 }
    if (!(b * b <= (1e-12 * (i + e)) ^ 2)) { print "FAIL: summary balance"; exit 1 } }' || fail=1
last=$(ls "$d"/run/snap_*.h5 | tail -1)
dup=$(h5dump -d /particles/id -y -w 0 "$last" | sed -n '/DATA {/,/}/p' | tr -c '0-9\n' '\n' |
    grep -E '^[0-9]+$' | sort | uniq -d | wc -l)
[ "$dup" = 0 ] || { echo "FAIL: $dup particle ids are repeated in $last"; fail=1; }

b=$T/hydro_restart
mkdir -p "$b"
cp "$d/case.ini" "$d/tri.csv" "$d/particles.h5" "$d/boundary.h5" "$b/"
(cd "$b" && "$SOLVE" --quiet --threads 1 --max-steps 2000 case.ini &&
    "$SOLVE" --quiet --threads 1 --restart case.ini) || { echo "FAIL: the restarted run failed"; exit 1; }
"$ANALYZE" same "$d/run" "$b/run" | tail -1
"$ANALYZE" same "$d/run" "$b/run" >/dev/null || fail=1
cmp "$d/run/flow.csv" "$b/run/flow.csv" || { echo "FAIL: flow.csv differs after the restart"; fail=1; }
(cd "$b" && "$SOLVE" --quiet --threads 2 --run run2 case.ini) || { echo "FAIL: the 2-thread run failed"; exit 1; }
"$ANALYZE" same "$d/run" "$b/run2" >/dev/null || { echo "FAIL: 2 threads differ from 1"; fail=1; }
cmp "$d/run/flow.csv" "$b/run2/flow.csv" || { echo "FAIL: flow.csv differs on 2 threads"; fail=1; }

d=$T/channel3d
mkdir -p "$d"
cat >"$d/case.ini" <<'INI'
[domain]
dim = 3
dx = 0.02
outflow = yes
[run]
t_end = 3
output_interval = 0.5
flow_interval = 0.05
[wall:channel]
box = 0 0 0 0.4 0.1 0.2
open = top xmax
[block:water]
box = 0 0 0 0.3 0.1 0.04
[inlet:up]
section = 0 0 0  0 0.1 0  0 0.1 0.06  0 0 0.06
velocity = 0.4
[outlet:down]
section = 0.3 0 0  0.3 0.1 0  0.3 0.1 0.2  0.3 0 0.2
INI
run_case "$d" --threads 1 || { echo "FAIL: the 3D run failed"; exit 1; }
"$ANALYZE" flow "$d/run" --inlet up --outlet down --from 2 --max-err 0.03 --max-balance 1e-12 ||
    fail=1

[ $fail = 0 ] || exit 1
echo "PASS: steady and hydrograph inflow, fixed-level outlet, volume balance, restart bitwise, 3D channel"
