#!/bin/bash
# bench case (sourced by bench/run.sh): stability stress.
CASES_ALL+=(stress)

# --- case 6: CFL sweeps per integrator (2D dam break and 2D still tank), a randomly perturbed
# still tank, a field-scale (H = 20 m) dam break and 1 against 2 threads -----------------------
# The sweep decides its next CFL from the last outcome (bisection in full mode), so
# bench/stress.py runs the simulations itself (1 thread each, OMP_WAIT_POLICY=passive, every run
# under `timeout`) as well as the analysis; see its docstring for the definitions. Failing runs
# are expected here: only a failure the instability detector missed (a hang, a silent NaN, an
# exit without the message), thread-dependent answers, or a failing reference run fail the case.
# Measured cost (shared 2-core machine): quick ~1-2 min, full ~3-5 min.
# BENCH_STRESS_TIMEOUT=S: limit per run (default 120 s; a run past it counts as a hang).
case_stress() {
    local mode=$1 base=$RUNS/stress ok=0 keep=()
    mkdir -p "$base"
    [ "$KEEP" = 0 ] || keep=(--keep)
    OMP_WAIT_POLICY=passive "$PY" bench/stress.py --mode "$mode" --runs "$base" --out "$RES" \
        --particles "$PARTICLES" --solve "$SOLVE" --timeout "${BENCH_STRESS_TIMEOUT:-120}" \
        "${keep[@]}" || {
        say "FAILED stress (see bench/results/stress.md)"
        echo "stress: detector miss, thread difference or failed reference run (bench/results/stress.md)" >>"$FAILS"
        ok=1
    }
    return $ok
}
