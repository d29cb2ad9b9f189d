#!/bin/bash
# Mutation check of the test suite: builds copies of this checkout with one deliberate bug each
# and runs a set of tests on each; a mutation the tests do not notice ("survived") is a hole in
# the suite. Each mutation is a file and an exact line replaced (the script stops if the line is
# not there, so a refactor cannot make a mutation silently vanish).
#   tools/mutation_check.sh [TEST_PATTERN ...]   (default: the patterns below)
# Prints one line per mutation (killed by which tests, or survived) and exits 1 if any survived.
# Takes about 3 minutes per mutation on 2 cores (a build and the tests).
set -u
ROOT=$(cd "$(dirname "$0")/.." && pwd)
TESTS=("$@")
[ ${#TESTS[@]} -gt 0 ] || TESTS=(test_wall_move test_interact still_water_2d dambreak_2d thin_wall_2d outflow_2d)

# NAME|FILE|LINE|REPLACEMENT (exact whole-line text, leading spaces included)
MUTATIONS=(
"SA wall pressure term sign flipped|stages/solve/wall_sa_inline.h|        for (int a = 0; a < dim; a++) acc[a] += pr2 * t->gv[a] + mg3[a];|        for (int a = 0; a < dim; a++) acc[a] -= pr2 * t->gv[a] - mg3[a];"
"frontier guard (reflection) removed|stages/solve/wall_sa_inline.h|    long refl = 0;|    return 0; long refl = 0;"
"density clamped at rho0 (leapfrog)|stages/solve/integrate.c|        s->ps.rho[i] += dt * s->drho[i];|        s->ps.rho[i] = fmax(s->par.rho0, s->ps.rho[i] + dt * s->drho[i]);"
)

W=$(mktemp -d)
trap 'git -C "$ROOT" worktree remove --force "$W/tree" >/dev/null 2>&1; rm -rf "$W"' EXIT
git -C "$ROOT" worktree add --detach "$W/tree" HEAD >/dev/null 2>&1 || { echo "mutation_check: cannot make a worktree" >&2; exit 1; }
cd "$W/tree" || exit 1
make -s -j2 all >/dev/null 2>&1 || { echo "mutation_check: the unmutated tree does not build" >&2; exit 1; }
survived=0
for m in "${MUTATIONS[@]}"; do
    IFS='|' read -r name file line repl <<<"$m"
    cp "$file" "$W/orig"
    if ! grep -qxF -- "$line" "$file"; then
        echo "mutation_check: '$name': the line is not in $file any more; update the mutation" >&2
        exit 1
    fi
    awk -v l="$line" -v r="$repl" '$0 == l { print r; next } { print }' "$W/orig" >"$file"
    killed=()
    if ! make -s -j2 all >"$W/build.log" 2>&1; then
        killed=("the build")
    else
        for t in "${TESTS[@]}"; do
            case $t in test_*) make -s "build/tests/$t" >/dev/null 2>&1 ;; esac
            tests/run.sh "$t" >"$W/t.log" 2>&1 || killed+=("$t")
        done
    fi
    cp "$W/orig" "$file"
    if [ ${#killed[@]} -gt 0 ]; then
        echo "killed    $name: ${killed[*]}"
    else
        echo "SURVIVED  $name (tests: ${TESTS[*]})"
        survived=$((survived + 1))
    fi
done
[ $survived -eq 0 ]
