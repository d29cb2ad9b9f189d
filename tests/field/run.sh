#!/bin/bash
# The field tier (`make test-field`): the two terrain studies run to their ends as a user runs
# them (`make -C pipelines/demo`, `make -C pipelines/malpasset`), then checks on what they
# wrote. What each check guards against:
#   finished         the study's make succeeded and run/summary.txt reaches the case's t_end
#                    (the regression this tier exists for: a study going unstable near its end)
#   ground           no fluid particle below the terrain surface at any snapshot (the solver's
#                    ground check, summary.txt below_terrain_max)
#   reflections      frontier-guard reflections per particle-step at most REFLECT_BOUND: a
#                    regression bound, 10 per 1e5 (today about 3 in the demo and 7.5 at
#                    Malpasset; the field-scale issue's target of under 1 per 1e5 is not met)
#   outputs          the GIS and damage products exist and are not empty (demo), the gauge
#                    table is written with a row per gauge (Malpasset)
#   gauges reached   the Malpasset flood reaches at least 8 of the 9 EDF gauges S6-S14 by its
#                    t_end (8 today; S14 is not reached)
# The volume balance is not checked here: without inlets the particles' masses never change,
# so it holds by construction (tests/physics/inlet_outlet_2d.sh checks it where it can fail).
# A study already up to date is not rerun (make decides); FIELD_CLEAN=1 cleans it first.
# Ends with the summary line "N passed, N failed"; exits 1 if any failed.
# Usage: tests/field/run.sh [STUDY ...]   (default: demo malpasset)
cd "$(dirname "$0")/../.." || exit 1
unset MAKEFLAGS MFLAGS MAKELEVEL
REFLECT_BOUND=1e-4
pass=0
fail=0

check() { # NAME CONDITION-RESULT(0 ok) MESSAGE
    if [ "$2" -eq 0 ]; then
        pass=$((pass + 1))
        echo "ok   $1"
    else
        fail=$((fail + 1))
        echo "FAIL $1: $3"
    fi
}

# the value of KEY in a "key = value" file, empty when absent
value_of() { awk -F' *= *' -v k="$2" '$1 == k { print $2; exit }' "$1" 2>/dev/null; }

# the case file's [run] t_end
case_t_end() { awk -F' *= *' '/^\[/ { run = ($0 == "[run]") } run && $1 == "t_end" { print $2 }' "$1"; }

study_common() { # STUDY: finished, ground, reflections
    local st=$1 d=pipelines/$1 sum=pipelines/$1/run/summary.txt
    [ "${FIELD_CLEAN:-0}" = 1 ] && make -s -C "$d" clean >/dev/null
    local t0=$SECONDS rc
    make -C "$d" >"build/test-logs/field_$st.log" 2>&1
    rc=$?
    echo "     $st: make exited $rc after $((SECONDS - t0)) s (log build/test-logs/field_$st.log)"
    check "$st make" "$rc" "make -C $d failed: $(tail -3 "build/test-logs/field_$st.log" | tr '\n' ' ')"
    local t_end t ok
    t_end=$(case_t_end "$d/case.ini")
    t=$(value_of "$sum" t)
    ok=$(awk -v t="$t" -v e="$t_end" 'BEGIN { print (t != "" && t + 1e-6 * e >= e) ? 0 : 1 }')
    check "$st finished" "$ok" "summary.txt t = '${t}', case t_end = $t_end"
    local below
    below=$(value_of "$sum" below_terrain_max)
    check "$st ground" "$([ "$below" = 0 ]; echo $?)" \
        "below_terrain_max = '${below}' (from t = $(value_of "$sum" below_terrain_first_t) s; the solver's log names the particles)"
    local refl psteps rate
    refl=$(value_of "$sum" reflections)
    psteps=$(awk -v r="$(value_of "$sum" particle_steps_per_s)" -v w="$(value_of "$sum" wall_s)" 'BEGIN { printf "%.0f", r * w }')
    rate=$(awk -v r="$refl" -v p="$psteps" 'BEGIN { if (r != "" && p > 0) printf "%.3g", r / p; else print "nan" }')
    ok=$(awk -v r="$rate" -v b="$REFLECT_BOUND" 'BEGIN { print (r != "nan" && r <= b) ? 0 : 1 }')
    echo "     $st: $refl reflections in $psteps particle-steps: $rate per particle-step"
    check "$st reflections" "$ok" "$rate reflections per particle-step > bound $REFLECT_BOUND"
}

nonempty() { # NAME FILE...
    local name=$1 f missing=""
    shift
    for f in "$@"; do [ -s "$f" ] || missing="$missing $f"; done
    check "$name" "$([ -z "$missing" ]; echo $?)" "missing or empty:$missing"
}

study_demo() {
    study_common demo
    local d=pipelines/demo
    nonempty "demo outputs" $d/maxfields/max_depth.tif $d/maxfields/arrival_time.tif \
        $d/maxfields/hazard_class.tif $d/maxfields/max_depth.png $d/run/grids.h5 $d/damage/summary.md \
        $d/study.qgs $d/maxfields/max_depth.qml
}

study_malpasset() {
    study_common malpasset
    local g=pipelines/malpasset/gauges.md rows reached
    rows=$(grep -c '^| S[0-9]' "$g" 2>/dev/null)
    check "malpasset gauge table" "$([ "${rows:-0}" -eq 9 ]; echo $?)" "$g has ${rows:-no} gauge rows of 9"
    reached=$(grep '^| S[0-9]' "$g" 2>/dev/null | grep -vc 'not reached')
    echo "     malpasset: $reached of ${rows:-0} gauges reached"
    check "malpasset gauges reached" "$([ "${reached:-0}" -ge 8 ]; echo $?)" "${reached:-0} of 9 gauges reached (at least 8)"
}

mkdir -p build/test-logs
studies=${*:-demo malpasset}
for st in $studies; do
    case $st in
    demo) study_demo ;;
    malpasset) study_malpasset ;;
    *) echo "tests/field/run.sh: no study '$st' (demo, malpasset)" >&2; exit 2 ;;
    esac
done
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
