# Shared helpers of the physics tests (sourced, not run: the runner only runs *.sh).
# Sets ROOT (repository root), PARTICLES, SOLVE, ANALYZE (absolute paths), REF (data/reference),
# and T, a fresh temporary directory removed on exit (kept when KEEP=1).
# run_case DIR [spate-solve options]: builds DIR/case.ini with spate-particles in DIR and runs
# spate-solve into DIR/run; prints the wall time; returns non-zero on failure.
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
PARTICLES=$ROOT/bin/spate-particles
SOLVE=$ROOT/bin/spate-solve
ANALYZE=$ROOT/build/tests/analyze
REF=$ROOT/data/reference
for b in "$PARTICLES" "$SOLVE" "$ANALYZE"; do
    if [ ! -x "$b" ]; then
        echo "$(basename "$0"): $b not found; run make (and make build/tests/analyze) first" >&2
        exit 1
    fi
done
# OpenMP threads that spin while waiting make the solver several times slower when the machine is
# busy with other work (measured: 2D dam break 2.4 s passive vs 17.8 s spinning, 2 threads, load 5
# on 2 cores); the results do not depend on it.
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}
T=$(mktemp -d)
if [ "${KEEP:-0}" = 1 ]; then
    trap 'echo "kept $T"' EXIT
else
    trap 'rm -rf "$T"' EXIT
fi

run_case() {
    local dir=$1
    shift
    local t0 t1 rc
    (cd "$dir" && "$PARTICLES" --quiet case.ini) || {
        echo "spate-particles failed on $dir/case.ini"
        return 1
    }
    t0=$(date +%s.%N)
    (cd "$dir" && "$SOLVE" --quiet --run run "$@" case.ini)
    rc=$?
    t1=$(date +%s.%N)
    echo "spate-solve $(basename "$dir"): exit $rc, wall $(awk "BEGIN{printf \"%.1f\", $t1 - $t0}") s, $(grep -E '^(steps|particles) =' "$dir/run/summary.txt" 2>/dev/null | tr '\n' ' ')"
    return $rc
}
