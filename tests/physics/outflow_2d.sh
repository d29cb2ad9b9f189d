#!/bin/bash
# Physics test (solver on terrain): with [domain] outflow = yes, particles leaving the
# domain box are removed and counted, not an error. Case: a 2D dam break (column 1 m x 2 m,
# dx 0.1 m) on a 4 m floor with no right wall, 2 s: the surge runs off the end of the floor and
# falls out of the domain box (the walls' and particles' bounding box plus 2R).
# Pass: the run succeeds; some particles left (outflow_particles > 0, fewer particles at the end);
# and volume is conserved exactly: sum of m/rho0 at t = 0 = sum at the end + outflow volume
# (relative 1e-9: masses are constant, only round-off differs); the XDMF index names each
# snapshot's own particle count.
set -u
source "$(dirname "$0")/common.bash"
d=$T/outflow
mkdir -p "$d"
cat >"$d/case.ini" <<'INI'
[domain]
dim = 2
dx = 0.1
outflow = yes
[run]
t_end = 2
output_interval = 0.5
[wall:floor]
polyline = 0 2.5  0 0  4 0
[block:water]
box = 0 0 1 2
INI
# no wall reflection: without the elastic wall reaction the guard put back 84 particles of the
# surge running off the floor's free end
run_case "$d" || { echo "FAIL: the run failed"; exit 1; }
source "$(dirname "$0")/../volume.bash"
v0=$(sum_mass "$d/run/snap_00000.h5")
last=$(ls "$d"/run/snap_*.h5 | tail -1)
v1=$(sum_mass "$last")
out=$(awk -F' = ' '$1 == "outflow_volume_m3" {print $2}' "$d/run/summary.txt")
nout=$(awk -F' = ' '$1 == "outflow_particles" {print $2}' "$d/run/summary.txt")
echo "volume at t = 0: $v0 m2, at the end: $v1 m2, outflow: $out m2 ($nout particles)"
awk -v a="$v0" -v b="$v1" -v o="$out" -v n="$nout" 'BEGIN {
    if (n + 0 <= 0) { print "FAIL: no particle left the domain"; exit 1 }
    e = (a - b - o) / a; if (e < 0) e = -e
    if (e > 1e-9) { printf "FAIL: volume not conserved: relative error %.3g\n", e; exit 1 }
    printf "volume conserved to %.2g relative\n", e }' || exit 1
n0=$(grep -c . <(h5dump -d /particles/id -y -w 0 "$d/run/snap_00000.h5" | sed -n '/DATA {/,/}/p' | tr ',' '\n' | grep -E '[0-9]'))
nl=$(awk -F' = ' '$1 == "particles" {print $2}' "$d/run/summary.txt")
grep -q "NumberOfElements=\"$n0\"" "$d/run/particles.xdmf" && grep -q "NumberOfElements=\"$nl\"" "$d/run/particles.xdmf" ||
    { echo "FAIL: particles.xdmf does not list the counts $n0 (t = 0) and $nl (end)"; exit 1; }
# summary.txt's output_wall_s: the part of the loop's wall time spent writing snapshots and the
# checkpoint (this run writes several), so 0 < output_wall_s <= wall_s; first_step_wall_s: the
# part the first step took, which is not an output, so 0 < first + output <= wall_s
awk -F' = ' '$1 == "wall_s" {w = $2} $1 == "output_wall_s" {o = $2; seen = 1}
    $1 == "first_step_wall_s" {f = $2; seenf = 1}
    END { if (!seen || !(o > 0) || !(o <= w)) {
              printf "FAIL: output_wall_s = %s not in (0, wall_s = %s]\n", o, w; exit 1 }
          if (!seenf || !(f > 0) || !(f + o <= w)) {
              printf "FAIL: first_step_wall_s = %s: not > 0, or with output_wall_s = %s over wall_s = %s\n", f, o, w
              exit 1 } }' \
    "$d/run/summary.txt" || exit 1
echo "PASS: $nout particles left through the outflow; $n0 -> $nl particles"
