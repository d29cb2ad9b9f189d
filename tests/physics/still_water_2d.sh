#!/bin/bash
# Physics test: water at rest in a 2D tank stays at rest.
# Tank 1 m wide, 0.8 m high (box wall, open top), water 0.5 m deep, dx = 0.02 m, default
# numerics, 2 s. On every snapshot (the worst of the run): RMS of (p - rho0 g (H - y)) over the
# particles deeper than 3 dx below the initial free surface < 2 % of rho0 g H, free-surface drift
# < 0.5 dx, max speed < 0.02 sqrt(g H); no wall reflection in the whole run (the frontier guard
# never had to put a particle back). Measured: worst RMS 1.4 % at t = 0.1 s, 0.6 % at 2 s.
# Checks the SA-SPH wall terms (floor, side walls and the two corners), the EOS and gravity.
set -u
source "$(dirname "$0")/common.bash"

still_tank_case "$T/still2d" 0.02 <<'INI'
; still_water_2d (tests/physics/still_water_2d.sh): hydrostatic rest in a 2D tank, 1 m x 0.8 m,
; water 0.5 m deep. Checks pressure against rho0 g (H - y), surface drift, spurious speed, mass.
[run]
t_end = 2
output_interval = 0.1
INI
run_case "$T/still2d" || exit 1
"$ANALYZE" still "$T/still2d/run" --depth 0.5 --dx 0.02 --dim 2 --rho0 1000 --g 9.81 \
    --x0 0 --x1 1 --y0 0 --y1 0.8 --max-rms 0.02 --max-drift 0.5 --max-speed 0.02 --max-reflections 0
