#!/bin/bash
# Physics test: start-up plane Couette flow, Morris, Fox & Zhu (1997) parameters.
# Channel L = 1e-3 m between no-slip SA walls (polylines at y = 0 and y = L, reaching 4 dx past
# the periodic range x in [0, 5e-4)), the lower wall fixed, the upper wall moving at V0 = 2.5e-5
# m/s along x from t = 0 ([wall:top] velocity), nu = 1e-6 m2/s, no body force, rho0 = 1000,
# c0 = 2.5e-4 m/s = 10 V0, no gravity, no artificial viscosity, no partial smoothing, dx = L/20.
# Velocity-profile L2 error sqrt(sum (u - u_ref(y))^2 / sum u_ref(y)^2) against the series
# solution (data/reference/morris1997_couette_startup.csv, linear between its 21 points) at
# t = 0.1125 s (column u_t0.1125s) and at t = 1.0 s against the steady profile u = V0 y/L (column
# u_steady; at t = 1 s = L^2/nu the slowest mode is down to exp(-pi^2) = 5e-5).
# Tolerances from the measured errors (L/dx = 20, 2 threads: 1.72 % at t = 0.1125 s, 0.82 %
# steady) with a margin of about 1.5: 2.5 % and 1.2 %. Checks the moving no-slip wall (wall
# velocity in the SA viscous term), the laminar viscosity and periodicity.
set -u
source "$(dirname "$0")/common.bash"

# dx = L / 20, no body force, the upper wall at V0
morris_channel_case "$T/couette" 5e-5 5e-4 -2e-4 7e-4 "0 0" "2.5e-5 0" <<'INI'
; couette_2d (tests/physics/couette_2d.sh): start-up Couette flow of Morris 1997, L = 1 mm,
; nu = 1e-6, upper wall at V0 = 2.5e-5 m/s, periodic in x, no-slip walls, dx = L/20.
[run]
t_end = 1.0
output_interval = 0.0225
checkpoint_interval = 1.0
INI
run_case "$T/couette" || exit 1
morris_profiles "$T/couette/run" "$REF/morris1997_couette_startup.csv" 0.025 0.012
