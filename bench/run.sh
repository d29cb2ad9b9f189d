#!/bin/bash
# spate benchmarks: accuracy and speed side by side (docs/architecture.md, "Tests and benchmarks").
#
# Usage: bench/run.sh [quick|full]      (make bench-quick / make bench)
#
# Every case is a file bench/cases/NN_NAME.sh defining case_NAME MODE that runs its simulations under
# bench/results/runs/NAME/ and then its analysis script bench/NAME.py, which writes
# bench/results/NAME*.csv, NAME*.png and a Markdown section bench/results/NAME.md.
# bench/report.py then assembles docs/benchmarks.md (machine, commit, date, the sections, the
# plots copied to docs/img/, and the quoted peer baselines of bench/peer_baselines.md).
# A new case (like Lobovsky, still water, Poiseuille/Couette, 3D dam break, stress tests,
# PySPH side by side) is one more bench/cases/ file and its analysis script.
#
# Environment:
#   BENCH_CASES="dambreak2d ..."  run only these cases (default: every case in bench/cases/)
#   BENCH_THREADS=N               OpenMP threads of the timed runs (default 2)
#   BENCH_DB2D_RES="20 40 80"     a/dx list of the 2D dam break (default 20 40 80 in both modes)
#   BENCH_KEEP_SNAPSHOTS=1        keep the snapshots once a case is analysed (default 0: delete;
#                                 the full dam break writes ~230 MB of them)
#   BENCH_REPORT=0                do not rewrite docs/benchmarks.md (while developing one case)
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

CASES=()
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

# timed DIR RUN CMD...: once the machine is quiet (wait_quiet), runs CMD with its output in
# DIR/RUN.log and its times in DIR/RUN.time; sets RC (its exit status), ELAPSED (s) and OTHERS
# (the cores other processes used meanwhile)
timed() {
    local dir=$1 run=$2 j0 j1 tm
    shift 2
    wait_quiet
    j0=$(cpu_jiffies)
    TIMEFORMAT='%R %U %S'
    { time { "$@" >"$dir/$run.log" 2>&1; }; } 2>"$dir/$run.time"
    RC=$?
    j1=$(cpu_jiffies)
    tm=$(tail -1 "$dir/$run.time")
    OTHERS=$(awk -v a="$j0" -v b="$j1" -v hz="$HZ" -v t="$tm" 'BEGIN {
        split(t, f, " "); o = ((b - a) / hz - f[2] - f[3]) / (f[1] > 0 ? f[1] : 1);
        printf "%.2f", o < 0 ? 0 : o }')
    ELAPSED=${tm%% *}
}

# timed_twice DIR RUN CMD...: CMD (a timed run, which sets RC, OTHERS and ELAPSED), repeated
# once when it succeeded but others used more than BENCH_RETRY_CORES; sets ATTEMPTS
timed_twice() {
    local dir=$1 run=$2
    shift 2
    ATTEMPTS=1
    "$@"
    if [ $RC -eq 0 ] && [ "$RETRY" != 0 ] &&
        awk -v o="$OTHERS" -v m="$RETRY_CORES" 'BEGIN { exit !(o > m) }'; then
        say "  $dir/$run: other processes used $OTHERS cores during the run ($ELAPSED s): repeating it"
        "$@"
        ATTEMPTS=2
    fi
}

# in_dir DIR CMD...: runs CMD in DIR (in a subshell)
in_dir() { (cd "$1" && shift && exec "$@"); }

# timed_solve DIR RUN THREADS: one spate-solve run; sets RC and OTHERS (cores used by others).
# SOLVE_QUIET (default --quiet): a case that sets it empty (local SOLVE_QUIET=) keeps the
# solver's info lines in DIR/RUN.log (the "done:" line has the boundary sweeps and reflections)
SOLVE_QUIET=--quiet
timed_solve() {
    local dir=$1 run=$2 threads=$3
    rm -f "$dir/$run/summary.txt"
    timed "$dir" "$run" in_dir "$dir" "$SOLVE" --run "$run" --threads "$threads" \
        ${SOLVE_QUIET:+"$SOLVE_QUIET"} case.ini
    printf 'other_cores = %s\nwaited_s = %s\nreal_s = %s\n' "$OTHERS" "$WAITED" "$ELAPSED" \
        >"$dir/$run.load"
}

# viewer_demo NAME WHAT PKG...: for a case that opens the demo study in a viewer: installs the
# viewer's Debian packages PKG (large, once; tools/deps.sh; not a dependency of make test) and
# brings pipelines/demo up to date (log RUNS/NAME/make.log). 0, or 1 after saying what failed
# (WHAT names the viewer) and noting it in the failures.
viewer_demo() {
    local name=$1 what=$2 dir=$RUNS/$1
    shift 2
    mkdir -p "$dir"
    if ! "$ROOT/tools/deps.sh" "$@" >"$dir/deps.log" 2>&1; then
        say "FAILED: $what ($*) is not installed: $(tail -1 "$dir/deps.log")"
        echo "$name: $what not installed" >>"$FAILS"
        return 1
    fi
    if ! make --no-print-directory -C "$ROOT/pipelines/demo" >"$dir/make.log" 2>&1; then
        say "FAILED: make in pipelines/demo:"
        tail -5 "$dir/make.log" | sed 's/^/    /'
        echo "$name: make in pipelines/demo failed" >>"$FAILS"
        return 1
    fi
}

# run_sim DIR RUN THREADS: DIR holds case.ini; builds particles.h5/boundary.h5 there and
# runs spate-solve into DIR/RUN. Logs: DIR/particles.log, DIR/RUN.log. Returns the exit status.
run_sim() {
    local dir=$1 run=$2 threads=$3 rc
    (cd "$dir" && "$PARTICLES" case.ini) >"$dir/particles.log" 2>&1
    rc=$?
    if [ $rc -ne 0 ]; then
        say "FAILED spate-particles in $dir (exit $rc):"
        tail -5 "$dir/particles.log" | sed 's/^/    /'
        echo "$dir: spate-particles exit $rc" >>"$FAILS"
        return $rc
    fi
    timed_twice "$dir" "$run" timed_solve "$dir" "$run" "$threads"
    echo "attempts = $ATTEMPTS" >>"$dir/$run.load"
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

# --- helpers of the case files -------------------------------------------------------------
# mode_list MODE OVERRIDE QUICK FULL: a case's list of runs: OVERRIDE (its BENCH_* variable)
# when set, else QUICK or FULL by MODE
mode_list() {
    if [ -n "$2" ]; then echo "$2"; elif [ "$1" = quick ]; then echo "$3"; else echo "$4"; fi
}

# run_series BASE PREFIX GEN N...: for each N, writes BASE/PREFIXN/case.ini with `GEN N` and runs
# run_sim there (run, THREADS threads); returns 1 when any run failed
run_series() {
    local base=$1 prefix=$2 gen=$3 n dir ok=0
    shift 3
    for n in "$@"; do
        dir=$base/$prefix$n
        mkdir -p "$dir"
        "$gen" "$n" >"$dir/case.ini"
        run_sim "$dir" run "$THREADS" || ok=1
    done
    return $ok
}

# resolution_case MODE NAME PREFIX GEN "N..." ARGS...: a case that runs one simulation per
# resolution N (run_series RUNS/NAME PREFIX GEN N...), analyses them with bench/NAME.py --mode MODE
# --runs RUNS/NAME --out RES --res N... ARGS... and drops their snapshots; 1 when anything failed
resolution_case() {
    local mode=$1 name=$2 prefix=$3 gen=$4 res=$5 ok=0
    shift 5
    mkdir -p "$RUNS/$name"
    # shellcheck disable=SC2086 # one argument per resolution
    run_series "$RUNS/$name" "$prefix" "$gen" $res || ok=1
    # shellcheck disable=SC2086 # one argument per resolution
    analyse "$name" --mode "$mode" --runs "$RUNS/$name" --out "$RES" --res $res "$@" || ok=1
    drop_snapshots "$RUNS/$name"
    return $ok
}

# analyse NAME ARGS...: the case's analysis bench/NAME.py ARGS; a failure is said and recorded in
# FAILS, and returns 1
analyse() {
    local name=$1
    shift
    "$PY" "bench/$name.py" "$@" && return 0
    say "FAILED analysis of $name"
    echo "$name: analysis failed" >>"$FAILS"
    return 1
}

# drop_snapshots BASE: deletes the snapshots of the runs under BASE unless BENCH_KEEP_SNAPSHOTS=1
drop_snapshots() {
    if [ "$KEEP" = 0 ]; then rm -f "$1"/*/run*/snap_*.h5; fi
}

# --- the cases: one file per case in bench/cases/, each defining case_NAME MODE and adding
# NAME to CASES_ALL (files are read in name order, which is the order of the report) -----------
CASES_ALL=()
for f in bench/cases/*.sh; do
    # shellcheck disable=SC1090 # the case files
    source "$f"
done
[ ${#CASES[@]} -eq 0 ] && CASES=("${CASES_ALL[@]}")

# --- main ------------------------------------------------------------------------------------
check_python
if [ ! -x "$PARTICLES" ] || [ ! -x "$SOLVE" ]; then
    echo "bench: bin/spate-particles or bin/spate-solve missing: run make first" >&2
    exit 1
fi
mkdir -p "$RES/bin"
: >"$FAILS"
# the binaries are copied first, so that a rebuild during the bench does not change them midway
# (copied under a temporary name and renamed: a binary another bench run is executing stays
# valid, where cp over it fails with "Text file busy")
for b in "$PARTICLES" "$SOLVE"; do
    cp "$b" "$RES/bin/.$(basename "$b").$$" && mv -f "$RES/bin/.$(basename "$b").$$" "$RES/bin/$(basename "$b")" || exit 1
done
PARTICLES=$ROOT/$RES/bin/spate-particles
SOLVE=$ROOT/$RES/bin/spate-solve
# the core-to-core latency probe of the scaling case (make bench builds it; without it the case
# runs without the probe)
PINGPONG=$ROOT/build/bench/pingpong
[ -x "$PINGPONG" ] || PINGPONG=""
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
[ "${BENCH_REPORT:-1}" = 0 ] || "$PY" bench/report.py --mode "$MODE" --results "$RES" --elapsed "$total" --threads "$THREADS" \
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
