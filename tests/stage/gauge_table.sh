#!/bin/bash
# Black-box test of tools/gauge_table.sh (a study's gauges against measured values): a points
# CSV with two gauges reached and one not, against data/reference/malpasset_edf_gauges.csv, gives
# the level difference in m and the arrival difference in %, "not reached" for the dry gauge,
# and the means over the gauges reached; a points CSV without an arrival_s column and a missing
# file each exit 1 with a message naming the file.
set -u
source "$(dirname "$0")/../lib.bash"
TOOL=$ROOT/tools/gauge_table.sh
REF=$ROOT/data/reference/malpasset_edf_gauges.csv
cat >"$T/points.csv" <<'CSV'
# spate-points: a comment line before the header
id,x,y,terrain_z_m,arrival_s,max_level_m,max_depth_m,time_of_max_depth_s
S6,1,2,3,12,86.0,5,3
S7,1,2,3,112.2,52.0,3,4
S8,1,2,3,,,0.000,
CSV
out=$("$TOOL" "$T/points.csv" "$REF") || fail "exit $? on good input"
grep -qF '| S6 | 86.0 | 84.2 | +1.8 | 12 | 10 | +18 % |' <<<"$out" || fail "S6 row: $(grep S6 <<<"$out")"
grep -qF '| S7 | 52.0 | 49.1 | +2.9 | 112 | 102 | +10 % |' <<<"$out" || fail "S7 row: $(grep S7 <<<"$out")"
grep -qF '| S8 | not reached | 54.0 |' <<<"$out" || fail "S8 row: $(grep S8 <<<"$out")"
grep -qF '| S9 | (not a point of the run) | 40.2 |' <<<"$out" || fail "S9 row: $(grep S9 <<<"$out")"
grep -qF 'Over the 2 gauges reached: mean |level difference| 2.3 m, mean |arrival difference| 14 %.' \
    <<<"$out" || fail "means: $(tail -1 <<<"$out")"
"$TOOL" "$T/points.csv" "$REF" "$T/g.md" && cmp -s "$T/g.md" <(printf '%s\n' "$out") ||
    fail "OUTPUT_MD differs from standard output"
printf 'id,x,y,max_level_m\nS6,1,2,80\n' >"$T/bad.csv"
msg=$("$TOOL" "$T/bad.csv" "$REF" 2>&1 >/dev/null)
rc=$?
[ $rc = 1 ] && grep -q "bad.csv: no id, max_level_m or arrival_s column" <<<"$msg" ||
    fail "no arrival column: exit $rc, '$msg'"
msg=$("$TOOL" "$T/none.csv" "$REF" 2>&1 >/dev/null)
rc=$?
[ $rc = 1 ] && grep -q "none.csv: cannot read" <<<"$msg" || fail "missing file: exit $rc, '$msg'"
finish gauge_table
