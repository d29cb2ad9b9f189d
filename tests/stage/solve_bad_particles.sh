#!/bin/bash
# Black-box test of what spate-solve must refuse before running, or let through:
# - particle files: a position, velocity or density that is not finite, a density or mass that
#   is not positive, an id that is negative or given twice (the solver once ran with all of
#   these, or read past an array on a NaN position), a file made at another dx or h than the
#   case's;
# - a --restart after the case changed rho0 or c0 (it once continued, or failed as a "density
#   instability");
# - a domain box stretched to billions of cells, snapshots that cannot fit on the disk (and,
#   warned of, very many);
# - let through: the sliver of a last step that lands on t_end is no collapse.
# Each refusal must exit 1 with an error naming the file, the dataset or constant and the
# particle, and leave the run directory as it was.
# Run from the repository root: tests/stage/solve_bad_particles.sh
set -u
. "$(dirname "$0")/../lib.bash"
for b in particles solve; do need_bin _ "$ROOT/bin/spate-$b"; done
build_helper "$ROOT/tests/stage/solve_editpart.c" "$T/editpart"

# case FILE [FLUID LINES...]: a small 2D dam break
case_file() {
    local f=$1
    shift
    { printf '[domain]\ndim = 2\ndx = 0.05\n[fluid]\n'; printf '%s\n' "$@"
      printf '[run]\nt_end = 0.02\noutput_interval = 0.01\n[wall:tank]\nbox = 0 0 1 0.5\n[block:column]\nbox = 0 0 0.3 0.3\n'; } >"$T/$f"
}
case_file good.ini
(cd "$T" && "$ROOT/bin/spate-particles" --quiet good.ini && "$ROOT/bin/spate-solve" --quiet good.ini) ||
    { echo "FAIL: the good case does not run"; exit 1; }
(cd "$T" && md5sum run/*) >"$T/run.md5"

# refused WHAT ARGS... -- WANT...: spate-solve ARGS exits 1, its error holding every WANT
refused() {
    local what=$1 args=() want
    shift
    while [ $# -gt 0 ] && [ "$1" != -- ]; do args+=("$1"); shift; done
    shift
    checks=$((checks + 1))
    (cd "$T" && timeout 60 "$ROOT/bin/spate-solve" "${args[@]}" >"$T/out" 2>&1)
    local rc=$?
    [ $rc -eq 1 ] || fail "$what: exit $rc, expected 1: $(cat "$T/out")"
    for want in "$@"; do
        grep -qF -- "$want" "$T/out" || fail "$what: the error lacks '$want': $(cat "$T/out")"
    done
    (cd "$T" && md5sum --quiet -c run.md5 >/dev/null 2>&1) || fail "$what: the run directory changed"
}

# edited WHAT FIELD INDEX VALUE WANT...: particles.h5 with one value changed is refused
edited() {
    local what=$1 field=$2 i=$3 v=$4
    shift 4
    "$T/editpart" "$T/particles.h5" "$T/bad.h5" "$field" "$i" "$v" || { fail "$what: cannot edit"; return; }
    refused "$what" --particles bad.h5 --run run good.ini -- "bad.h5" "$@"
}
edited "x NaN" x 3 nan "/particles/x" "particle 3" "must be finite"
edited "vy inf" vy 0 inf "/particles/vy" "particle 0" "must be finite"
edited "rho 0" rho 5 0 "/particles/rho" "particle 5" "must be positive"
edited "mass 0" mass 2 0 "/particles/mass" "particle 2" "must be positive"
edited "mass < 0" mass 1 -1 "/particles/mass" "particle 1"
edited "id < 0" id 4 -7 "/particles/id" "particle 4 has id -7"
edited "id twice" id 4 3 "/particles/id" "id 3 is given to more than one particle"

case_file dx.ini
sed -i 's/^dx = 0.05/dx = 0.04/' "$T/dx.ini"
refused "case dx 0.04, particles at 0.05" --run run dx.ini -- "dx.ini" "dx 0.04 m" "dx 0.05 m" "rerun spate-particles"
case_file hdx.ini
sed -i 's/^dx = 0.05/dx = 0.05\nh_over_dx = 1.5/' "$T/hdx.ini"
refused "case h 1.5 dx, particles at 1.3 dx" --run run hdx.ini -- "h 0.075 m" "h 0.065 m"

case_file rho.ini "rho0 = 1020"
refused "restart with another rho0" --restart rho.ini -- "checkpoint.h5" "rho0 (kg/m3) = 1000" "1020" "without --restart"
case_file c0.ini "c0 = 40"
refused "restart with another c0" --restart c0.ini -- "checkpoint.h5" "c0 (m/s)" "40"

# snapshots: 2e10 of them cannot fit on any disk (refused up front), 20001 are warned of
case_file many.ini
sed -i 's/^output_interval = 0.01/output_interval = 1e-12/' "$T/many.ini"
refused "2e10 snapshots" --run run many.ini -- "many.ini" "makes 20000000001 snapshots" "GB free for run"
checks=$((checks + 1))
sed -i 's/^output_interval = 1e-12/output_interval = 1e-6/' "$T/many.ini"
(cd "$T" && "$ROOT/bin/spate-solve" --max-steps 1 --run many many.ini >"$T/out" 2>&1) || fail "20001 snapshots: $(cat "$T/out")"
grep -q "warning: many.ini: \[run\] output_interval = 1e-06 s makes 20001 snapshots" "$T/out" ||
    fail "20001 snapshots: no warning: $(cat "$T/out")"

# a wall 1e9 m away stretches the domain box to 4e9 cells: refused before allocating them
case_file far.ini
printf '[wall:far]\npolyline = 1e9 0 1e9 1\n' >>"$T/far.ini"
(cd "$T" && "$ROOT/bin/spate-particles" --quiet --particles far.h5 --boundary farb.h5 far.ini) ||
    fail "far wall: spate-particles refused it"
refused "far wall" --particles far.h5 --boundary farb.h5 --run run far.ini -- "far.ini" "the domain box" "cells of the kernel radius" "more than the grid can number"

# a t_end just past an output time, and a t_end far below any step: the last step is cut short
# to land on t_end, which is no collapse (it once stopped as "time step below dt_min")
for te in 0.0200000002 1e-12; do
    checks=$((checks + 1))
    case_file sliver.ini
    sed -i "s/^t_end = 0.02/t_end = $te/" "$T/sliver.ini"
    (cd "$T" && "$ROOT/bin/spate-solve" --quiet --run sliver sliver.ini >"$T/out" 2>&1) ||
        fail "t_end = $te: $(cat "$T/out")"
    grep -q "^t = " "$T/sliver/summary.txt" 2>/dev/null || fail "t_end = $te: no summary.txt"
done

# the same case restarts (the checks do not refuse a good restart)
checks=$((checks + 1))
sed -i 's/^t_end = 0.02/t_end = 0.03/' "$T/good.ini"
(cd "$T" && "$ROOT/bin/spate-solve" --quiet --restart good.ini >"$T/out" 2>&1) || fail "good restart: $(cat "$T/out")"

finish solve_bad_particles
