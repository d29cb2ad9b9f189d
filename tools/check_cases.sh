#!/bin/bash
# The check cases of a refactor: runs a fixed set of short solver runs with this checkout's
# binaries and keeps each run's checkpoint, so that two builds can be compared bit for bit.
#   tools/check_cases.sh run OUTDIR        runs the cases into OUTDIR/<case>.h5
#   tools/check_cases.sh compare REF NEW   compares the /particles and /solver/scalars of each
#                                          pair (h5diff); exits 1 if any differs
# Cases (a few minutes on 2 cores): the 2D dam break on 1 and 2 threads, Euler, Heun, Tait with
# delta-SPH and the Wendland kernel, boundary_refresh > 0, the 3D box, the periodic Poiseuille
# channel, and 300 steps of the demo terrain (its front stages are run once into OUTDIR/demo).
set -u
ROOT=$(cd "$(dirname "$0")/.." && pwd)
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}
usage() { sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }

# case NAME THREADS STEPS NUMERICS SOURCE [FLUID]: SOURCE's case with its [numerics] replaced
lab() {
    local name=$1 th=$2 st=$3 num=$4 src=$5 fluid=${6:-} d=$W/$1
    mkdir -p "$d"
    awk '/^\[numerics\]/ { skip = 1; next } /^\[/ { skip = 0 } !skip' "$src" >"$d/case.ini"
    [ -n "$fluid" ] && sed -i "s/^\[fluid\]/[fluid]\n$fluid/" "$d/case.ini"
    printf '[numerics]\n%b\n' "$num" >>"$d/case.ini"
    (cd "$d" && "$ROOT/bin/spate-particles" --quiet case.ini &&
        "$ROOT/bin/spate-solve" --quiet --threads "$th" --max-steps "$st" case.ini) ||
        { echo "check_cases: $name failed" >&2; return 1; }
    cp "$d/run/checkpoint.h5" "$OUT/$name.h5"
}

demo() {
    local d=$OUT/demo
    if [ ! -f "$d/particles.h5" ]; then
        mkdir -p "$d"
        sed "s#\.\./\.\./data#$ROOT/data#" "$ROOT/pipelines/demo/case.ini" >"$d/case.ini"
        (cd "$d" && "$ROOT/bin/spate-dem" --quiet case.ini && "$ROOT/bin/spate-extrude" --quiet case.ini &&
            "$ROOT/bin/spate-perimeter" --quiet --scene scene.h5 case.ini &&
            "$ROOT/bin/spate-particles" --quiet case.ini) || { echo "check_cases: demo stages failed" >&2; return 1; }
    fi
    (cd "$d" && rm -rf run && "$ROOT/bin/spate-solve" --quiet --threads 2 --max-steps 300 case.ini) ||
        { echo "check_cases: demo failed" >&2; return 1; }
    cp "$d/run/checkpoint.h5" "$OUT/demo.h5"
}

case "${1:-}" in
run)
    [ $# = 2 ] || usage
    OUT=$(mkdir -p "$2" && cd "$2" && pwd)
    W=$(mktemp -d)
    trap 'rm -rf "$W"' EXIT
    P=$ROOT/pipelines
    rc=0
    lab db2d_1 1 400 "cfl = 0.2" "$P/dambreak2d/case.ini" || rc=1
    lab db2d_2 2 400 "cfl = 0.2" "$P/dambreak2d/case.ini" || rc=1
    lab euler 2 300 "integrator = euler\ncfl = 0.03" "$P/dambreak2d/case.ini" || rc=1
    lab heun 2 200 "integrator = heun\ncfl = 0.2" "$P/dambreak2d/case.ini" || rc=1
    lab tait_delta 2 200 "cfl = 0.2\ndelta = 0.1\nkernel = wendland" "$P/dambreak2d/case.ini" "eos = tait" || rc=1
    lab refresh 1 200 "cfl = 0.2\nboundary_refresh = 0.2" "$P/dambreak2d/case.ini" || rc=1
    lab box3d 2 60 "cfl = 0.2" "$P/still3d/case.ini" || rc=1
    lab pois 1 300 "alpha = 0\ntheta_p = 0\ntheta_u = 0" "$P/poiseuille2d/case.ini" || rc=1
    demo || rc=1
    exit $rc
    ;;
compare)
    [ $# = 3 ] || usage
    bad=0
    for f in "$2"/*.h5; do
        n=$(basename "$f")
        if h5diff -q "$f" "$3/$n" /particles /particles >/dev/null 2>&1 &&
            h5diff -q "$f" "$3/$n" /solver/scalars /solver/scalars >/dev/null 2>&1; then
            echo "same $n"
        else
            echo "DIFF $n"
            bad=1
        fi
    done
    exit $bad
    ;;
*) usage ;;
esac
