#!/bin/bash
# Black-box test of spate-solve's inlets and outlets on bad inputs. Run from the repository root:
#   tests/stage/solve_inlet_bad_inputs.sh
# A hydrograph whose time does not increase, one with a negative discharge, a row that is not
# two numbers, a missing hydrograph file, an inlet outside the domain box, an inlet above its
# level (no wet lattice point), a non-planar 3D section and case-file mistakes (no law, two laws,
# a segment of the wrong length) must each exit 1 with one error naming the file and the line.
# A good case runs. Exits 0 only if every check passes; prints each failed check.
set -u

source "$(dirname "$0")/../lib.bash"
need_bin SOLVE "${SPATE_SOLVE:-$ROOT/bin/spate-solve}"
need_bin PART "${SPATE_PARTICLES:-$ROOT/bin/spate-particles}"

# write_case DIR INLET_KEYS [DIM3]: a small flume (inlet on its left wall, outlet at x = 0.8)
write_case() {
    mkdir -p "$1"
    if [ "${3:-}" = 3 ]; then
        cat >"$1/case.ini" <<INI
[domain]
dim = 3
dx = 0.05
[run]
t_end = 0.02
[wall:tank]
box = 0 0 0 1 0.3 0.5
[block:water]
box = 0 0 0 0.3 0.3 0.1
[inlet:up]
$2
INI
    else
        cat >"$1/case.ini" <<INI
[domain]
dim = 2
dx = 0.05
outflow = yes
[run]
t_end = 0.02
[wall:bed]
polyline = 0 0.5  0 0  1 0
[block:water]
box = 0 0 0.3 0.1
[inlet:up]
$2
[outlet:down]
section = 0.8 0 0.8 0.5
INI
    fi
}

# expect NAME DIR PATTERN: spate-solve in DIR exits 1 with one error line matching PATTERN
expect() {
    local name=$1 dir=$2 pat=$3 out rc
    (cd "$dir" && "$PART" --quiet case.ini) >"$dir/part.out" 2>&1
    out=$(cd "$dir" && "$SOLVE" --quiet case.ini 2>&1)
    rc=$?
    if [ $rc -ne 1 ]; then
        fail "$name: exit $rc (want 1): $out"
    elif ! grep -qE "$pat" <<<"$out"; then
        fail "$name: the error does not match '$pat': $out"
    else
        echo "ok: $name: $(grep error <<<"$out" | head -1)"
    fi
}

good="section = 0 0 0 0.5
level = 0.1
discharge = q.csv"

d=$T/good
write_case "$d" "$good"
printf 't,Q\n0,0.01\n1,0.02\n' >"$d/q.csv"
(cd "$d" && "$PART" --quiet case.ini && "$SOLVE" --quiet case.ini) >"$d/out" 2>&1 ||
    fail "the good case failed: $(cat "$d/out")"
grep -q '^volume_balance_m3 = ' "$d/run/summary.txt" 2>/dev/null ||
    fail "the good case's summary.txt has no volume_balance_m3"
[ -s "$d/run/flow.csv" ] || fail "the good case wrote no run/flow.csv"

# bad_hydrograph DIR NAME CSV PATTERN: the good case in $T/DIR with the hydrograph q.csv holding
# CSV (printf escapes) must fail as expect NAME PATTERN says
bad_hydrograph() {
    local d=$T/$1
    write_case "$d" "$good"
    printf '%b' "$3" >"$d/q.csv"
    expect "$2" "$d" "$4"
}
bad_hydrograph time "time not increasing" '# a comment\nt,Q\n0,0.01\n1,0.02\n0.5,0.02\n' \
    "q\.csv:5: time 0\.5 does not increase \(1 on line 4"
bad_hydrograph negative "negative discharge" 't,Q\n0,0.01\n1,-0.02\n' \
    "q\.csv:3: discharge -0\.02 is negative"
bad_hydrograph row "malformed row" 't,Q\n0,0.01\n1;0.02\n' "q\.csv:3: expected a row 't, Q'"

d=$T/missing
write_case "$d" "$good"
expect "missing hydrograph" "$d" "q\.csv: cannot read the hydrograph of \[inlet:up\]"

d=$T/outside
write_case "$d" "section = -0.5 0 -0.5 0.5
level = 0.1
velocity = 0.2"
expect "inlet outside the domain" "$d" "case\.ini:11: \[inlet:up\] section: its lattice point .* outside the domain box"

d=$T/dry
write_case "$d" "section = 0 0.2 0 0.5
level = 0.1
velocity = 0.2"
expect "inlet above its level" "$d" "case\.ini:11: \[inlet:up\] has no wet lattice point"

d=$T/nonplanar
write_case "$d" "section = 0 0 0  0 0.3 0  0 0.3 0.2  0.05 0 0.2
velocity = 0.2" 3
expect "non-planar 3D section" "$d" "case\.ini:10: \[inlet:up\] section: vertex [0-9]: the polygon is not planar and convex"

d=$T/nolaw
write_case "$d" "section = 0 0 0 0.5"
expect "no law" "$d" "case\.ini:11: \[inlet:up\] needs a law"

d=$T/twolaws
write_case "$d" "section = 0 0 0 0.5
velocity = 0.2
discharge = q.csv"
expect "two laws" "$d" "case\.ini:14: \[inlet:up\] discharge: an inlet has one law, but velocity is set on line 13"

d=$T/segment
write_case "$d" "section = 0 0 0 0.5 0 0.6
velocity = 0.2"
expect "segment of 6 numbers" "$d" "case\.ini:12: \[inlet:up\] section: expected a segment x0 y0 x1 y1"

[ $fails = 0 ] || { echo "$fails checks failed"; exit 1; }
echo "PASS: every bad inlet input names its file and line"
