#!/bin/bash
# Physics test: a wall thinner than the kernel support separates the water on its two sides.
# Tank 1.01 m wide, 0.8 m high (box wall, open top), dx = 0.02 m; a wall 0.6 m high and 0.01 m
# = 0.5 dx thick at x = 0.5 .. 0.51 (a polyline: its two sides and its top), so particles on the
# two sides are 1.5 dx apart, well within R = 2.6 dx. Default numerics, 2 s.
# - one_side: water 0.5 m deep on the left, the right empty;
# - two_levels: water 0.5 m deep on the left, 0.3 m on the right. Without the pair loop's
#   visibility rule the two bodies interact through the wall (RMS pressure error 2.3 % on the
#   left, 3.1 % on the right, 15-17 % next to the wall).
# Pass, on each body (analyze still, the particles of each side selected by their initial x):
# no wall reflection (no particle had to be put back from behind a face), free-surface drift
# < 0.5 dx and max speed < 0.02 sqrt(g H) on every snapshot; RMS of (p - rho0 g (H - y)) over the
# particles deeper than 3 dx < 2 % of rho0 g H on every snapshot from t = 0.5 s (the start
# transient, printed: 2.0 % on the right at 0.1 s, a known gap).
set -u
source "$(dirname "$0")/common.bash"

write_case() { # write_case DIR [extra block sections]
    tank_case "$1" 2 0.02 "0 0 1.01 0.8" left "0 0 0.5 0.5" <<INI
; thin_wall_2d (tests/physics/thin_wall_2d.sh): water at rest beside a wall 0.5 dx thick.
[run]
t_end = 2
output_interval = 0.1

[wall:thin]
polyline = 0.5 0 0.5 0.6 0.51 0.6 0.51 0
$2
INI
}

still() { # still RUN_DIR DEPTH X0 X1
    "$ANALYZE" still "$1" --depth "$2" --dx 0.02 --dim 2 --rho0 1000 --g 9.81 \
        --x0 "$3" --x1 "$4" --y0 0 --y1 0.8 --select-x0 "$3" --select-x1 "$4" \
        --max-rms 0.02 --max-drift 0.5 --max-speed 0.02 --max-reflections 0 --settle 0.5
}

fail=0
write_case "$T/one_side" ""
run_case "$T/one_side" || exit 1
still "$T/one_side/run" 0.5 0 0.5 || fail=1

write_case "$T/two_levels" "
[block:right]
box = 0.51 0 1.01 0.3"
run_case "$T/two_levels" || exit 1
still "$T/two_levels/run" 0.5 0 0.5 || fail=1
still "$T/two_levels/run" 0.3 0.51 1.01 || fail=1
exit $fail
