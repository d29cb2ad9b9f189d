#!/bin/bash
# Physics test (the small version of bench/stress.py): stability stress beyond
# instability_detector.sh (which checks the leapfrog at cfl = 2 and a narrow rho_max band).
#   field_ok      field-scale 2D dam break, a = 10 m column 20 m high, tank 150 m, a/dx = 20,
#                 leapfrog at the default cfl, to T = t sqrt(2g/a) = 3.15 (c0 = 198 m/s, fronts at
#                 ~20 m/s): exits 0 and the front is within 12 % RMS of Koshizuka & Oka for
#                 T <= 3.1 (measured 6.1 %, the same as at a = 1 m: the flow is Froude-similar)
#                 with every snapshot's particles inside the tank (analyze front/still bounds).
#   field_heun2   the same at cfl = 2 with the Heun integrator, and
#   still_euler   the still tank of still_water_2d.sh with the symplectic Euler at cfl = 0.2
#                 (the bench measures it stable only at <= 0.025): both must be stopped by the
#                 detector: exit 1 within 60 s (timeout = failure), "unstable: step N, t = ...,
#                 particle ..." on stderr, and no non-finite value ("nan"/"inf") in the message.
# Runs in ~3 s on one thread.
set -u
source "$(dirname "$0")/common.bash"

dambreak10() { # dambreak10 DIR INTEGRATOR CFL
    tank_case "$1" 2 0.5 "0 0 150 25" column "0 0 10 20" <<INI
; stress_detector (tests/physics/stress_detector.sh): field-scale 2D dam break, a = 10 m,
; column 10 m x 20 m, tank 150 m x 25 m (open top), a/dx = 20, $2 at cfl = $3.
[numerics]
integrator = $2
cfl = $3

[run]
t_end = 2.25
output_interval = 0.075
INI
}

# check_fires NAME: DIR $T/NAME holds case.ini
check_fires() {
    local name=$1 d=$T/$1 rc
    (cd "$d" && "$PARTICLES" --quiet case.ini) || { fail "$name: spate-particles failed"; return; }
    (cd "$d" && timeout 60 "$SOLVE" --quiet --threads 1 --run run case.ini) >"$d/out" 2>"$d/err"
    rc=$?
    echo "$name: exit $rc; stderr:"
    sed 's/^/    /' "$d/err"
    [ $rc -eq 124 ] && fail "$name: no instability detected within 60 s (timeout)"
    [ $rc -eq 1 ] || fail "$name: exit $rc, expected 1"
    grep -Eq "unstable: step [0-9]+, t = [0-9.eE+-]+ s.*particle [0-9]+" "$d/err" ||
        fail "$name: stderr lacks 'unstable: step N, t = T s ... particle ID'"
    grep -Eqi "unstable:.*(nan|inf)" "$d/err" && fail "$name: the message holds a non-finite value"
}

dambreak10 "$T/field_ok" leapfrog 0.2
if run_case "$T/field_ok" --threads 1; then
    "$ANALYZE" front "$T/field_ok/run" --a 10 --g 9.81 --tmax 3.1 --max-err 0.12 \
        --ref "$REF/koshizuka_oka_1996_exp_front.csv" || fail "field_ok: front error"
else
    fail "field_ok: spate-solve failed"
fi

dambreak10 "$T/field_heun2" heun 2
check_fires field_heun2

still_tank_case "$T/still_euler" 0.02 <<'INI'
; stress_detector (tests/physics/stress_detector.sh): still tank 1 m x 0.8 m, water 0.5 m deep,
; dx = 0.02, symplectic Euler at cfl = 0.2 (unstable: the detector must stop it).
[numerics]
integrator = euler
cfl = 0.2

[run]
t_end = 1
output_interval = 0.1
INI
check_fires still_euler

finish stress_detector
