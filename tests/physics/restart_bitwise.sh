#!/bin/bash
# Physics test: a run killed with SIGKILL and restarted from its checkpoint ends in the
# same state as an uninterrupted run, bitwise, with one thread.
# Case: the 2D dam break of dambreak_2d.sh at a/dx = 10, t_end = 0.4 s, checkpoints every 0.02 s
# (snapshots every 0.05 s, so checkpoints fall between snapshots too), with bed roughness.
# Run A: uninterrupted, --threads 1. Run B: --threads 1 in the background, killed with SIGKILL
# once it has written a checkpoint (run/checkpoint.h5 exists) while still running; the kill must
# land before the run finished (no summary.txt) and the checkpoint must be earlier than t_end,
# otherwise the attempt is repeated. Then `spate-solve --restart` in the same run directory.
# Pass: `analyze same` finds the last snapshots bitwise identical, and both runs have the same
# number of snapshots.
# The same with [numerics] boundary_refresh = 0.2 (a 3D box, below), whose reused boundary terms
# are checkpoint state of the boundary method (/solver/bt, bcx, bcv): a run stopped half-way by
# --max-steps and resumed with --restart ends like the uninterrupted one, bitwise.
set -u
source "$(dirname "$0")/common.bash"

write_case() {
    dambreak_case "$1" 0.1 <<'INI'
; restart_bitwise (tests/physics/restart_bitwise.sh): 2D dam break a = 1 m, a/dx = 10, 0.4 s,
; checkpoints every 0.02 s. Checks that SIGKILL + --restart reproduces the uninterrupted run bitwise.
[fluid]
; bed roughness: stateless between steps but for the last dt its limiter reads
manning = 0.02

[run]
t_end = 0.4
output_interval = 0.05
checkpoint_interval = 0.02
INI
}

# a 3D box with the water sliding into its corners: corner particles get swept terms, which
# boundary_refresh = 0.2 reuses (82 sweeps in 122 steps)
write_refresh_case() {
    mkdir -p "$1"
    cat >"$1/case.ini" <<'INI'
[domain]
dim = 3
dx = 0.05
[run]
t_end = 0.1
output_interval = 0.05
checkpoint_interval = 0.05
[wall:tank]
box = 0 0 0 0.5 0.5 0.8
[block:water]
box = 0 0 0 0.5 0.5 0.5
velocity = 0.2 0.1 0
[numerics]
boundary_refresh = 0.2
INI
}

write_case "$T/a"
write_case "$T/b"
run_case "$T/a" --threads 1 || exit 1
nsnap_a=$(ls "$T/a/run"/snap_*.h5 | wc -l)

ckpt_time() {
    h5dump -a /time "$1" 2>/dev/null | awk '/\(0\):/ {print $2}'
}

(cd "$T/b" && "$PARTICLES" --quiet case.ini) || exit 1
killed=0
for attempt in $(seq 1 30); do
    rm -rf "$T/b/run"
    (cd "$T/b" && exec "$SOLVE" --quiet --threads 1 --run run case.ini) >"$T/b/log" 2>&1 &
    pid=$!
    # poll tightly: the whole run takes a fraction of a second
    while kill -0 "$pid" 2>/dev/null && [ ! -e "$T/b/run/checkpoint.h5" ]; do
        sleep 0.001
    done
    kill -KILL "$pid" 2>/dev/null
    wait "$pid" 2>/dev/null
    status=$?
    tc=$(ckpt_time "$T/b/run/checkpoint.h5")
    if [ "$status" -eq 137 ] && [ ! -e "$T/b/run/summary.txt" ] && [ -n "$tc" ] &&
        awk "BEGIN{exit !($tc < 0.4 - 1e-9)}"; then
        killed=1
        break
    fi
    echo "attempt $attempt: run not killed mid-way (exit $status, checkpoint t = ${tc:-none}); retrying"
done
if [ $killed -eq 0 ]; then
    echo "FAIL: could not kill run B between its first checkpoint and its end in 30 attempts"
    exit 1
fi
echo "run B killed with SIGKILL (attempt $attempt): checkpoint at t = $tc s," \
    "$(ls "$T/b/run"/snap_*.h5 2>/dev/null | wc -l) snapshots on disk," \
    "tmp files: $(ls "$T/b/run"/*.tmp 2>/dev/null | wc -l)"

t0=$(date +%s.%N)
(cd "$T/b" && "$SOLVE" --quiet --threads 1 --run run --restart case.ini)
rc=$?
echo "restart: exit $rc, wall $(awk "BEGIN{printf \"%.2f\", $(date +%s.%N) - $t0}") s"
[ $rc -eq 0 ] || { echo "FAIL: restart exited $rc"; exit 1; }

fail=0
"$ANALYZE" same "$T/a/run" "$T/b/run" || fail=1
nsnap_b=$(ls "$T/b/run"/snap_*.h5 | wc -l)
echo "snapshots: uninterrupted $nsnap_a, killed + restarted $nsnap_b"
[ "$nsnap_a" -eq "$nsnap_b" ] || { echo "FAIL: snapshot counts differ"; fail=1; }
ls "$T/b/run"/*.tmp >/dev/null 2>&1 && { echo "FAIL: tmp files left: $(ls "$T/b/run"/*.tmp)"; fail=1; }

write_refresh_case "$T/c"
write_refresh_case "$T/d"
run_case "$T/c" --threads 1 >/dev/null || { echo "FAIL: refresh run c"; exit 1; }
steps=$(awk -F' = ' '$1 == "steps" {print $2}' "$T/c/run/summary.txt")
run_case "$T/d" --threads 1 --max-steps $((steps / 2)) >/dev/null || { echo "FAIL: refresh run d"; exit 1; }
rm -f "$T/d/run/summary.txt"
(cd "$T/d" && "$SOLVE" --quiet --threads 1 --run run --restart case.ini) ||
    { echo "FAIL: refresh restart"; exit 1; }
echo "boundary_refresh = 0.2: $steps steps, stopped at $((steps / 2)) and restarted"
"$ANALYZE" same "$T/c/run" "$T/d/run" || fail=1
[ $fail -eq 0 ] && echo "restart_bitwise: pass"
exit $fail
