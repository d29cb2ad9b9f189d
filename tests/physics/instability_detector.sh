#!/bin/bash
# Physics test: the instability detector stops a blowing-up run cleanly.
# Two cases, both the 2D dam break of dambreak_2d.sh (a = 1 m, a/dx = 20, 0.7225 s):
#   cfl = 2.0   far above the stable limit of the time step (default 0.2): the run blows up;
#   rho_max = 1.0001   a density band the hydrostatic column leaves at once (rho = 1.005 rho0
#               at the bottom).
# Each must: exit 1 within 120 s (a timeout is a failure); print on stderr a message containing
# "unstable: step" and "particle"; leave a readable snapshot (the last good one, kind
# "snapshot") whose time is not later than the time in the message, and no *.tmp file.
set -u
source "$(dirname "$0")/common.bash"

# check_unstable NAME EXTRA_NUMERICS_LINE
check_unstable() {
    local name=$1 extra=$2 d=$T/$1 rc t0 t1
    dambreak_case "$d" 0.05 <<INI
; instability_detector (tests/physics/instability_detector.sh), case $name: 2D dam break
; a = 1 m, a/dx = 20 with '$extra'. Checks that spate-solve stops with exit 1, a message naming
; step, time, particle and cause, and keeps the last good snapshot.
[numerics]
$extra

[run]
t_end = 0.7225
output_interval = 0.01
INI
    (cd "$d" && "$PARTICLES" --quiet case.ini) || { fail "$name: spate-particles failed"; return; }
    t0=$(date +%s.%N)
    (cd "$d" && timeout 120 "$SOLVE" --quiet --run run case.ini) >"$d/out" 2>"$d/err"
    rc=$?
    t1=$(date +%s.%N)
    echo "$name: exit $rc after $(awk "BEGIN{printf \"%.2f\", $t1 - $t0}") s; stderr:"
    sed 's/^/    /' "$d/err"
    [ $rc -eq 124 ] && fail "$name: no instability detected within 120 s (timeout)"
    [ $rc -eq 1 ] || fail "$name: exit $rc, expected 1"
    grep -q "unstable: step" "$d/err" || fail "$name: stderr lacks 'unstable: step'"
    grep -q "particle" "$d/err" || fail "$name: stderr lacks 'particle'"
    local last
    last=$(ls "$d/run"/snap_*.h5 2>/dev/null | sort | tail -1)
    if [ -z "$last" ]; then
        fail "$name: no snapshot left in run/"
        return
    fi
    h5dump -H "$last" >/dev/null 2>&1 || fail "$name: $last is not a readable HDF5 file"
    h5dump -a /spate_kind "$last" 2>/dev/null | grep -q '"snapshot"' ||
        fail "$name: $last has no spate_kind \"snapshot\""
    local ts tu
    ts=$(h5dump -a /time "$last" 2>/dev/null | awk '/\(0\):/ {print $2}')
    tu=$(sed -n 's/.*unstable: step [0-9]*, t = \([^ ]*\) s.*/\1/p' "$d/err" | head -1)
    echo "    last snapshot $(basename "$last") at t = ${ts:-?} s; instability at t = ${tu:-?} s"
    if [ -n "$ts" ] && [ -n "$tu" ]; then
        awk "BEGIN{exit !($ts <= $tu)}" || fail "$name: last snapshot (t = $ts) is after the instability (t = $tu)"
    else
        fail "$name: cannot read the snapshot time or the time in the message"
    fi
    ls "$d/run"/*.tmp >/dev/null 2>&1 && fail "$name: tmp files left: $(ls "$d/run"/*.tmp)"
}

check_unstable cfl2 "cfl = 2.0"
check_unstable rhomax "rho_max = 1.0001"

finish instability_detector
