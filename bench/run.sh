#!/bin/bash
# spate benchmarks: accuracy and speed side by side (DESIGN.md "Tests and benchmarks", issues 2 and 5).
#
# Usage: bench/run.sh [quick|full]      (make bench-quick / make bench)
#
# Every case is a shell function case_NAME MODE that runs its simulations under
# bench/results/runs/NAME/ and then its analysis script bench/NAME.py, which writes
# bench/results/NAME*.csv, NAME*.png and a Markdown section bench/results/NAME.md.
# bench/report.py then assembles docs/benchmarks.md (machine, commit, date, the sections, the
# plots copied to docs/img/, and the quoted peer baselines of bench/peer_baselines.md).
# A new case (issue 5: Lobovsky, still water, Poiseuille/Couette, 3D dam break, stress tests,
# PySPH side by side) is one more case_NAME function, its analysis script, and its name in CASES.
#
# Environment:
#   BENCH_CASES="dambreak2d ..."  run only these cases (default: all of CASES)
#   BENCH_THREADS=N               OpenMP threads of the timed runs (default 2)
#   BENCH_DB2D_RES="20 40 80"     a/dx list of the 2D dam break (default: quick 20 40, full 20 40 80)
#   BENCH_KEEP_SNAPSHOTS=1        keep the snapshots once a case is analysed (default 0: delete;
#                                 the full dam break writes ~230 MB of them)
#   BENCH_QUIET_WAIT=S, BENCH_QUIET_CORES=C, BENCH_RETRY=0|1, BENCH_RETRY_CORES=C
#                                 waiting for a quiet machine and repeating disturbed runs
#                                 (defaults 180 s, 0.3 cores, 1, 0.25 cores; see run_sim below)
#
# Exit status: 0 when every case ran and was analysed, 1 otherwise (the report is still written,
# with the failed runs marked), 2 usage.
set -u
cd "$(dirname "$0")/.." || exit 2
ROOT=$(pwd)
MODE=${1:-full}
case "$MODE" in
quick | full) ;;
-h | --help)
    sed -n '2,/^set -u/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'
    exit 0
    ;;
*)
    echo "usage: bench/run.sh [quick|full]" >&2
    exit 2
    ;;
esac

CASES=(dambreak2d)
[ -n "${BENCH_CASES:-}" ] && read -r -a CASES <<<"$BENCH_CASES"
THREADS=${BENCH_THREADS:-2}
KEEP=${BENCH_KEEP_SNAPSHOTS:-0}
PY=/usr/bin/python3
RES=bench/results
RUNS=$RES/runs
FAILS=$RES/failures.txt
PARTICLES=$ROOT/bin/spate-particles
SOLVE=$ROOT/bin/spate-solve

say() { echo "bench: $*"; }

# --- dependencies: Debian's python3 with numpy, h5py, matplotlib ----------------------------
check_python() {
    "$ROOT/tools/deps.sh" python3 python3-numpy python3-h5py python3-matplotlib || exit 1
}

# --- running one simulation -----------------------------------------------------------------
# The machine may be shared: a timed run first waits (up to BENCH_QUIET_WAIT s) until other
# processes use at most BENCH_QUIET_CORES cores, and the CPU time the others used during the run
# is measured from /proc/stat (machine busy time less the run's own user + system time) and
# recorded next to the run (DIR/RUN.load: other_cores = average cores used by others). A run the
# others disturbed by more than BENCH_RETRY_CORES is repeated once (BENCH_RETRY=0: never).
HZ=$(getconf CLK_TCK 2>/dev/null || echo 100)
QUIET_WAIT=${BENCH_QUIET_WAIT:-180}
QUIET_CORES=${BENCH_QUIET_CORES:-0.3}
RETRY=${BENCH_RETRY:-1}
RETRY_CORES=${BENCH_RETRY_CORES:-0.25}

cpu_jiffies() { awk '/^cpu /{ print $2 + $3 + $4 + $7 + $8 + $9; exit }' /proc/stat; }

# others_busy SECONDS: cores kept busy by other processes during a sample (this shell sleeps)
others_busy() {
    local a b
    a=$(cpu_jiffies)
    sleep "$1"
    b=$(cpu_jiffies)
    awk -v a="$a" -v b="$b" -v hz="$HZ" -v s="$1" 'BEGIN { printf "%.2f", (b - a) / hz / s }'
}

wait_quiet() { # sets WAITED
    local busy
    WAITED=0
    while :; do
        busy=$(others_busy 2)
        awk -v b="$busy" -v q="$QUIET_CORES" 'BEGIN { exit !(b <= q) }' && return 0
        if [ "$WAITED" -ge "$QUIET_WAIT" ]; then
            say "  the machine is still busy (others use $busy cores) after $WAITED s: timing anyway"
            return 0
        fi
        [ "$WAITED" -eq 0 ] && say "  waiting for a quiet machine (others use $busy cores) ..."
        sleep 8
        WAITED=$((WAITED + 10))
    done
}

# timed_solve DIR RUN THREADS: one spate-solve run; sets RC and OTHERS (cores used by others)
timed_solve() {
    local dir=$1 run=$2 threads=$3 j0 j1 tm
    wait_quiet
    rm -f "$dir/$run/summary.txt"
    j0=$(cpu_jiffies)
    TIMEFORMAT='%R %U %S'
    { time { (cd "$dir" && exec "$SOLVE" --run "$run" --threads "$threads" --quiet case.ini) \
        >"$dir/$run.log" 2>&1; }; } 2>"$dir/$run.time"
    RC=$?
    j1=$(cpu_jiffies)
    tm=$(tail -1 "$dir/$run.time")
    OTHERS=$(awk -v a="$j0" -v b="$j1" -v hz="$HZ" -v t="$tm" 'BEGIN {
        split(t, f, " "); o = ((b - a) / hz - f[2] - f[3]) / (f[1] > 0 ? f[1] : 1);
        printf "%.2f", o < 0 ? 0 : o }')
    ELAPSED=${tm%% *}
    printf 'other_cores = %s\nwaited_s = %s\nreal_s = %s\n' "$OTHERS" "$WAITED" "$ELAPSED" \
        >"$dir/$run.load"
}

# run_sim DIR RUN THREADS: DIR holds case.ini; builds particles.h5/boundary.h5 there and
# runs spate-solve into DIR/RUN. Logs: DIR/particles.log, DIR/RUN.log. Returns the exit status.
run_sim() {
    local dir=$1 run=$2 threads=$3 rc attempts=1
    (cd "$dir" && "$PARTICLES" case.ini) >"$dir/particles.log" 2>&1
    rc=$?
    if [ $rc -ne 0 ]; then
        say "FAILED spate-particles in $dir (exit $rc):"
        tail -5 "$dir/particles.log" | sed 's/^/    /'
        echo "$dir: spate-particles exit $rc" >>"$FAILS"
        return $rc
    fi
    timed_solve "$dir" "$run" "$threads"
    if [ $RC -eq 0 ] && [ "$RETRY" != 0 ] &&
        awk -v o="$OTHERS" -v m="$RETRY_CORES" 'BEGIN { exit !(o > m) }'; then
        say "  $dir/$run: other processes used $OTHERS cores during the run ($ELAPSED s): repeating it"
        timed_solve "$dir" "$run" "$threads"
        attempts=2
    fi
    echo "attempts = $attempts" >>"$dir/$run.load"
    rc=$RC
    if [ $rc -ne 0 ] || [ ! -f "$dir/$run/summary.txt" ]; then
        [ $rc -eq 0 ] && rc=1
        say "FAILED spate-solve in $dir/$run (exit $rc, $ELAPSED s):"
        tail -5 "$dir/$run.log" | sed 's/^/    /'
        echo "$dir/$run: spate-solve exit $rc" >>"$FAILS"
        return $rc
    fi
    say "  $dir/$run: $(awk -F' = ' '$1=="steps"{s=$2} $1=="particles"{n=$2} $1=="particle_steps_per_s"{r=$2}
        END {printf "%s particles, %s steps, %.3g particle-steps/s", n, s, r}' "$dir/$run/summary.txt"), $threads thread(s), $ELAPSED s, others used $OTHERS cores"
    return 0
}

# --- case 1: 2D dam break, column a x 2a (and a x a) against the left wall, tank 15a ---------
# a = 1 m. Tank: [wall:tank] box 0 0 15 2.5, open top, free slip; default fluid and numerics.
# Both modes run to t = 2.1 s: T = t sqrt(2g/a) = 9.30 (Martin & Moyce a = 2.25 in has front data
# up to T = 9.24) and tau = t sqrt(g/a) = 6.58 (residual-height data up to tau = 6.29). The cost
# was measured before choosing (quiet machine, 2 cores, 1.4-1.8 M particle-steps/s): a/dx = 80 is
# 12,800 particles x 22,574 steps, ~165 s; the whole full bench took ~4 min and the quick one
# ~1 min plus any waiting for a quiet machine, well inside the 30 and 10 minute budgets, so the
# end time is not shortened. (a/dx = 160 to the same end time would take about 25-30 min:
# BENCH_DB2D_RES="20 40 80 160" adds it.)
DB2D_T_END=2.1
DB2D_OUT=0.01
db2d_case() { # db2d_case A_OVER_DX HEIGHT_OVER_A > case.ini
    local adx=$1 hn=$2 dx
    dx=$(awk -v n="$adx" 'BEGIN { printf "%.10g", 1.0 / n }')
    cat <<EOF
; spate bench: 2D dam break, column a = 1 m wide, ${hn}a high, against the left wall of a tank
; 15a long and 2.5a high (open top), dry bed, a/dx = $adx; fluid and numerics at their defaults.
; Generated by bench/run.sh; do not edit.
[domain]
dim = 2
dx = $dx

[run]
t_end = $DB2D_T_END
output_interval = $DB2D_OUT
checkpoint_interval = $DB2D_T_END

[wall:tank]
box = 0 0 15 2.5
open = top

[block:water]
box = 0 0 1 $hn
EOF
}

case_dambreak2d() {
    local mode=$1 res adx dir ok=0 mid sq
    if [ -n "${BENCH_DB2D_RES:-}" ]; then res=$BENCH_DB2D_RES
    elif [ "$mode" = quick ]; then res="20 40"
    else res="20 40 80"; fi
    mid=40 # the square column and the 1-thread run use a/dx = 40 in both modes
    local base=$RUNS/dambreak2d
    mkdir -p "$base"
    for adx in $res; do
        dir=$base/adx$adx
        mkdir -p "$dir"
        db2d_case "$adx" 2 >"$dir/case.ini"
        run_sim "$dir" run "$THREADS" || ok=1
    done
    # thread scaling: the same a/dx = 40 run on 1 thread
    if [[ " $res " == *" $mid "* ]]; then run_sim "$base/adx$mid" run_1t 1 || ok=1; fi
    # square column a x a (n^2 = 1) for the residual-height comparison
    sq=$base/square_adx$mid
    mkdir -p "$sq"
    db2d_case "$mid" 1 >"$sq/case.ini"
    run_sim "$sq" run "$THREADS" || ok=1

    # shellcheck disable=SC2086 # one argument per resolution
    "$PY" bench/dambreak2d.py --mode "$mode" --runs "$base" --out "$RES" --res $res \
        --mid "$mid" --t-end "$DB2D_T_END" --output-interval "$DB2D_OUT" || {
        say "FAILED analysis of dambreak2d"
        echo "dambreak2d: analysis failed" >>"$FAILS"
        ok=1
    }
    if [ "$KEEP" = 0 ]; then rm -f "$base"/*/run*/snap_*.h5; fi
    return $ok
}

# --- main ------------------------------------------------------------------------------------
check_python
if [ ! -x "$PARTICLES" ] || [ ! -x "$SOLVE" ]; then
    echo "bench: bin/spate-particles or bin/spate-solve missing: run make first" >&2
    exit 1
fi
mkdir -p "$RES/bin"
: >"$FAILS"
# the binaries are copied first, so that a rebuild during the bench does not change them midway
cp "$PARTICLES" "$SOLVE" "$RES/bin/" || exit 1
PARTICLES=$ROOT/$RES/bin/spate-particles
SOLVE=$ROOT/$RES/bin/spate-solve
start=$(date +%s)
say "mode $MODE, cases: ${CASES[*]}, $THREADS thread(s) for the timed runs"
status=0
for c in "${CASES[@]}"; do
    if ! declare -F "case_$c" >/dev/null; then
        echo "bench: unknown case '$c'" >&2
        echo "$c: unknown case" >>"$FAILS"
        status=1
        continue
    fi
    say "case $c"
    c0=$(date +%s)
    "case_$c" "$MODE" || status=1
    say "case $c done in $(($(date +%s) - c0)) s"
done
total=$(($(date +%s) - start))
"$PY" bench/report.py --mode "$MODE" --results "$RES" --elapsed "$total" --threads "$THREADS" \
    --out docs/benchmarks.md --cases "${CASES[@]}" || {
    say "FAILED writing docs/benchmarks.md"
    status=1
}
if [ $status -ne 0 ] || [ -s "$FAILS" ]; then
    say "FAILED after $total s; failures:"
    sed 's/^/    /' "$FAILS"
    exit 1
fi
say "done in $total s: results in $RES/, report in docs/benchmarks.md"
