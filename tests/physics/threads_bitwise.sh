#!/bin/bash
# Physics test: the solver's results do not depend on the thread count, and the
# snapshot compression does not change what a snapshot holds. The pair loop gathers in a fixed
# order, the parallel counting sort is stable and gives the same order for any thread count, and
# the pair passes and boundary terms only move their thread cuts (by measured time), never the
# order of a particle's sums; [run] snapshot_deflate only changes how the files are stored.
# Case: the 2D dam break of restart_bitwise.sh at a/dx = 25, 0.4 s (1,250 particles: above the
# 1024 elements from which datasets are chunked and compressed; the surge runs along the bed,
# so near-wall particles and the cuts move every step) and a 3D box with a corner-heavy block
# (edges and corners take the SA ray sweep), each run on 1 and 2 threads; the 2D case once more
# on 2 threads with snapshot_deflate = 4. The 2D case has bed roughness (its columns' sums are
# serial, in particle order).
# Pass: `analyze same` finds the last snapshots bitwise identical between 1 and 2 threads (2D and
# 3D) and between the default and the deflated run; the default snapshots are stored without a
# filter and the deflated ones with deflate (h5dump -p).
set -u
source "$(dirname "$0")/common.bash"

write_2d() { # write_2d DIR [extra [run] lines]
    dambreak_case "$1" 0.04 <<INI
[fluid]
manning = 0.02

[run]
t_end = 0.4
output_interval = 0.1
$2
INI
}

write_3d() { # the tank open at the top (zmax)
    tank_case "$1" 3 0.05 "0 0 0  1 0.5 0.6" water "0 0 0  0.4 0.5 0.4" <<'INI'
[run]
t_end = 0.1
output_interval = 0.05
INI
}

fail=0
write_2d "$T/a1" ""
write_2d "$T/a2" ""
write_2d "$T/az" "snapshot_deflate = 4"
write_3d "$T/b1"
write_3d "$T/b2"
run_case "$T/a1" --threads 1 || exit 1
run_case "$T/a2" --threads 2 || exit 1
run_case "$T/az" --threads 2 || exit 1
run_case "$T/b1" --threads 1 || exit 1
run_case "$T/b2" --threads 2 || exit 1
"$ANALYZE" same "$T/a1/run" "$T/a2/run" || { echo "FAIL: 2D, 1 and 2 threads differ"; fail=1; }
"$ANALYZE" same "$T/b1/run" "$T/b2/run" || { echo "FAIL: 3D, 1 and 2 threads differ"; fail=1; }
"$ANALYZE" same "$T/a2/run" "$T/az/run" || { echo "FAIL: snapshot_deflate changed the data"; fail=1; }
last=$(basename "$(ls "$T/a2/run"/snap_*.h5 | tail -1)")
if h5dump -p -d /particles/x "$T/a2/run/$last" | grep -q DEFLATE; then
    echo "FAIL: default snapshot $last is deflated"
    fail=1
fi
if ! h5dump -p -d /particles/x "$T/az/run/$last" | grep -q DEFLATE; then
    echo "FAIL: snapshot $last of the snapshot_deflate = 4 run is not deflated"
    fail=1
fi
[ $fail -eq 0 ] && echo "threads_bitwise: pass (2D, 3D: 1 = 2 threads; deflate stores the same data)"
exit $fail
