# Shared set-up of the black-box tests (tests/stage, tests/pipeline, tests/physics); sourced, not
# run. Sets ROOT (the repository root, absolute) and T (a fresh temporary folder, removed on exit;
# kept and named when KEEP is set to anything but 0), exports OMP_WAIT_POLICY=passive (unless set)
# and offers need_bin, need_tools, the failure counter (fail, fails, checks) and finish.
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

# need_bin VAR PATH [HOW]: sets VAR to the absolute path of the executable PATH; when there is
# none, says so (and HOW to make it, by default "run make first") and exits 1.
need_bin() {
    if [ ! -x "$2" ]; then
        echo "$(basename "$0" .sh): $2 not found; ${3:-run make first}" >&2
        exit 1
    fi
    printf -v "$1" '%s' "$(cd "$(dirname "$2")" && pwd)/$(basename "$2")"
}

# need_tools TOOL...: exits 1 naming the first TOOL that is not on the PATH.
need_tools() {
    local tool
    for tool; do
        command -v "$tool" >/dev/null 2>&1 || { echo "$(basename "$0" .sh): $tool not found" >&2; exit 1; }
    done
}

# OpenMP threads that spin while waiting make the solver several times slower when the machine is
# busy with other work (measured: 2D dam break 2.4 s passive vs 17.8 s spinning, 2 threads, load 5
# on 2 cores); the results do not depend on it.
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}

T=$(mktemp -d)
if [ -n "${KEEP:-}" ] && [ "$KEEP" != 0 ]; then
    trap 'echo "kept $T"' EXIT
else
    trap 'rm -rf "$T"' EXIT
fi

# fail MESSAGE: prints "FAIL: MESSAGE" and counts it in fails (checks counts what a test checked).
fails=0
checks=0
fail() {
    echo "FAIL: $*"
    fails=$((fails + 1))
}

# finish NAME: exits 0 when fail counted nothing (printing "NAME: N checks passed", or "NAME: pass"
# where the test counts no checks), else prints the count of failures and exits 1.
finish() {
    if [ $fails -eq 0 ]; then
        if [ $checks -gt 0 ]; then echo "$1: $checks checks passed"; else echo "$1: pass"; fi
        exit 0
    fi
    echo "$1: $fails failure(s)"
    exit 1
}

# build_helper SRC OUT: compiles the C helper SRC (tests/stage/*_mkgrids.c) against
# build/libspate.a into OUT; says why and exits 1 when it cannot.
build_helper() {
    if [ ! -f "$ROOT/build/libspate.a" ]; then
        echo "$(basename "$0" .sh): $ROOT/build/libspate.a not found; run make first" >&2
        exit 1
    fi
    # shellcheck disable=SC2046
    if ! cc -std=c11 -D_DEFAULT_SOURCE -I"$ROOT/common" $(pkg-config --cflags hdf5-serial inih gdal) \
        -o "$2" "$1" "$ROOT/build/libspate.a" \
        $(pkg-config --libs hdf5-serial inih gdal assimp) -lm -fopenmp 2>"$T/cc.log"; then
        echo "$(basename "$0" .sh): cannot compile $1: $(head -5 "$T/cc.log")" >&2
        exit 1
    fi
}

# small_tank_case FILE [T_END]: writes FILE, a small 2D lab case: water 1 m x 1 m (dx 0.1 m, 100
# particles) in a tank 2 m wide and 1.5 m high, to t_end = T_END (default 0.05 s), a snapshot every
# 0.025 s.
small_tank_case() {
    cat >"$1" <<CASE
[domain]
dim = 2
dx = 0.1
[run]
t_end = ${2:-0.05}
output_interval = 0.025
[wall:tank]
box = 0 0 2 1.5
[block:water]
box = 0 0 1 1
CASE
}

# check_help_and_usage OPTION...: one check of the command line of the stage $BIN: --help exits 0
# and names every OPTION; no case file, and an unknown option (--bogus), exit 2.
check_help_and_usage() {
    local out opt
    checks=$((checks + 1))
    out=$("$BIN" --help 2>&1) || fail "--help exited $?"
    for opt; do
        case $out in *"$opt"*) ;; *) fail "--help does not mention $opt" ;; esac
    done
    "$BIN" >/dev/null 2>&1
    [ $? -eq 2 ] || fail "no case file: expected exit 2"
    "$BIN" --bogus x.ini >/dev/null 2>&1
    [ $? -eq 2 ] || fail "unknown option: expected exit 2"
}

# values FILE OBJECT [-a]: the numbers of an HDF5 dataset (or with -a an attribute), one per line,
# in row order; NaN as "nan"
values() {
    local opt=-d
    [ "${3:-}" = -a ] && opt=-a
    h5dump -m %.17g -y -w 0 $opt "$2" "$1" 2>/dev/null |
        sed -n '/DATA {/,/}/p' | sed '1d;$d' | tr ',' '\n' | tr -d ' ' | sed '/^$/d'
}
