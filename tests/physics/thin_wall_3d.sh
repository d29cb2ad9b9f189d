#!/bin/bash
# Physics test: the 3D form of thin_wall_2d.sh. Tank 0.615 x 0.3 x 0.6 m (box wall, open top),
# dx = 0.03 m; across it a wall 0.45 m high and 0.015 m = 0.5 dx thick at x = 0.3 .. 0.315 (a
# closed box wall: six quads, its ends and foot on the tank's walls and floor). Water 0.3 m deep
# on the left, 0.15 m on the right, default numerics, 1 s. Without the pair loop's visibility
# rule the two bodies interact through the wall (RMS pressure error 3.0 % on the left, 6.2 % on
# the right, 16-25 % next to the wall).
# Pass, on each body (analyze still, the particles of each side selected by their initial x):
# no wall reflection (no particle had to be put back from behind a face), free-surface drift
# < 0.5 dx and max speed < 0.02 sqrt(g H) on every snapshot; RMS of (p - rho0 g (H - z)) over the
# particles deeper than 3 dx < 2 % of rho0 g H on the last snapshot only (--settle 1): the start
# transient reads 2.8 % (left) and 4.9 % (right, 0.15 m deep) at 0.1 s and 2.0 % on the right at
# 0.5 s, a known gap the test prints.
set -u
source "$(dirname "$0")/common.bash"

tank_case "$T/two_levels" 3 0.03 "0 0 0 0.615 0.3 0.6" left "0 0 0 0.3 0.3 0.3" <<'INI'
; thin_wall_3d (tests/physics/thin_wall_3d.sh): water at rest on both sides of a wall 0.5 dx thick.
[run]
t_end = 1
output_interval = 0.1

[wall:thin]
box = 0.3 0 0 0.315 0.3 0.45
open = none

[block:right]
box = 0.315 0 0 0.615 0.3 0.15
INI

still() { # still DEPTH X0 X1
    "$ANALYZE" still "$T/two_levels/run" --depth "$1" --dx 0.03 --dim 3 --rho0 1000 --g 9.81 \
        --x0 "$2" --x1 "$3" --y0 0 --y1 0.3 --z0 0 --z1 0.6 --select-x0 "$2" --select-x1 "$3" \
        --max-rms 0.02 --max-drift 0.5 --max-speed 0.02 --max-reflections 0 --settle 1
}

run_case "$T/two_levels" || exit 1
fail=0
still 0.3 0 0.3 || fail=1
still 0.15 0.315 0.615 || fail=1
exit $fail
