#!/bin/bash
# Physics test: the quadratic wall drag ([fluid] wall_drag = C_f) exerts the wall shear stress
# tau = rho C_f u^2 over the bed's area, and nothing else. A layer of water H = 0.1 m deep on a
# flat bed, periodic along x over L = 0.1 m, slides at u0 = 1 m/s with C_f = 0.005. Over the
# first 40 steps its x-momentum changes by -tau L t with drag, and by nothing measurable without
# (no pressure gradient along x, no approaching pairs in a uniform slide). Bound: 3 % of
# tau L t: the drag is spread by SA-SPH's wall integral, whose sum over the particles is the
# bed's area only up to the lattice's discreteness (0.993 of it as C_f -> 0, measured), and the
# bottom row slows by about 1 % over the 40 steps, which lowers its u^2 by 2 %. A drag spread
# without the factor 2 of the fluid's half kernel at the wall would give 0.5.
set -u
source "$(dirname "$0")/common.bash"
mk() {
    mkdir -p "$1"
    cat >"$1/case.ini" <<INI
[domain]
dim = 2
dx = 0.005
periodic_x = 0 0.1
[fluid]
wall_drag = $2
[run]
t_end = 1
output_interval = 1
[wall:bed]
polyline = -0.05 0  0.15 0
; a lid far above the water, so that the walls span the block
[wall:lid]
polyline = 0.15 0.3  -0.05 0.3
[block:water]
box = 0 0 0.1 0.1
velocity = 1 0
INI
}
mk "$T/off" 0
mk "$T/on" 0.005
for c in off on; do
    run_case "$T/$c" --threads 1 --max-steps 40 >/dev/null || { echo "FAIL: run $c"; exit 1; }
done
fail=0
read -r t0 p0 _ <<<"$("$ANALYZE" momentum "$T/on/run" | head -1)"
read -r t1 p1 _ <<<"$("$ANALYZE" momentum "$T/on/run" | tail -1)"
read -r _ q0 _ <<<"$("$ANALYZE" momentum "$T/off/run" | head -1)"
read -r _ q1 _ <<<"$("$ANALYZE" momentum "$T/off/run" | tail -1)"
# tau L t with rho 1000, C_f 0.005, u0 1, L 0.1
awk -v t0="$t0" -v t1="$t1" -v p0="$p0" -v p1="$p1" -v q0="$q0" -v q1="$q1" 'BEGIN {
    want = -1000 * 0.005 * 1 * 1 * 0.1 * (t1 - t0); got = p1 - p0; free = q1 - q0;
    printf "t = %.5g s: momentum change with drag %.6g, without %.3g, tau L t = %.6g (ratio %.4f)\n",
        t1 - t0, got, free, want, got / want;
    bad = 0;
    if (!(t1 > t0)) { print "FAIL: no time elapsed"; bad = 1 }
    if (!(got / want > 0.97 && got / want < 1.03)) { print "FAIL: drag force off by more than 3 %"; bad = 1 }
    if (!(free * free < (0.01 * want) * (0.01 * want))) { print "FAIL: the layer without drag changed momentum"; bad = 1 }
    exit bad }' || fail=1
[ $fail = 0 ] && echo "wall_drag_2d: pass"
exit $fail
