#!/bin/bash
# Runs the whole suite: cmocka unit tests (build/tests/test_*, each case counted), black-box
# stage tests (tests/stage/*.sh) and physics tests (tests/physics/*.sh), each script counted by
# the checks it reports ("NAME: N checks passed"; one for a script that counts none). Ends with
# the summary line "N passed, N failed"; exits non-zero if any failed.
# Usage: tests/run.sh [PATTERN]   (only tests whose name contains PATTERN)
cd "$(dirname "$0")/.." || exit 1
# under `make test` (-j or not) the tests' own makes must not inherit this make's flags and
# jobserver: the jobserver's descriptors are not passed to this script
unset MAKEFLAGS MFLAGS MAKELEVEL
pattern=${1:-}
pass=0
fail=0
failed=()
log_dir=build/test-logs
mkdir -p "$log_dir"

run_unit() {
    local bin=$1 name out ok bad
    name=$(basename "$bin")
    out="$log_dir/$name.log"
    CMOCKA_MESSAGE_OUTPUT=TAP "$bin" >"$out" 2>&1
    local rc=$?
    ok=$(grep -c '^ok ' "$out")
    bad=$(grep -c '^not ok ' "$out")
    if [ "$rc" -ne 0 ] && [ "$bad" -eq 0 ]; then bad=1; fi
    pass=$((pass + ok))
    fail=$((fail + bad))
    if [ "$bad" -gt 0 ]; then
        failed+=("$name")
        echo "FAIL $name ($bad failed, log $out)"
        grep -A3 '^not ok' "$out" | head -20
    else
        echo "ok   $name ($ok)"
    fi
}

run_script() {
    local script=$1 name out t0 t1
    name=$(basename "$script" .sh)
    out="$log_dir/$name.log"
    t0=$(date +%s)
    bash "$script" >"$out" 2>&1
    local rc=$?
    t1=$(date +%s)
    # a script counts its checks: "NAME: N checks passed" when it passes, its FAIL lines when
    # it fails (one at least either way)
    local n
    if [ "$rc" -eq 0 ]; then
        n=$(sed -n "s/^$name: \([0-9][0-9]*\) checks passed$/\1/p" "$out" | tail -1)
        pass=$((pass + ${n:-1}))
        echo "ok   $name (${n:-1}, $((t1 - t0)) s)"
    else
        n=$(grep -c '^ *FAIL' "$out")
        [ "$n" -gt 0 ] || n=1
        fail=$((fail + n))
        failed+=("$name")
        echo "FAIL $name ($n failed, exit $rc, log $out)"
        tail -15 "$out"
    fi
}

for bin in build/tests/test_*; do
    [ -x "$bin" ] || continue
    [[ -z "$pattern" || "$bin" == *"$pattern"* ]] || continue
    run_unit "$bin"
done
for script in tests/stage/*.sh tests/pipeline/*.sh tests/physics/*.sh; do
    [ -f "$script" ] || continue
    [[ -z "$pattern" || "$script" == *"$pattern"* ]] || continue
    run_script "$script"
done
[ ${#failed[@]} -gt 0 ] && echo "failed: ${failed[*]}"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
