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

mkdir -p "$T/couette"
cat >"$T/couette/case.ini" <<'INI'
; couette_2d (tests/physics/couette_2d.sh): start-up Couette flow of Morris 1997, L = 1 mm,
; nu = 1e-6, upper wall at V0 = 2.5e-5 m/s, periodic in x, no-slip walls, dx = L/20.
[domain]
dim = 2
dx = 5e-5                   ; L / 20
periodic_x = 0 5e-4

[fluid]
rho0 = 1000
nu = 1e-6
c0 = 2.5e-4
gravity = 0 0

[numerics]
alpha = 0
theta_u = 0
theta_p = 0

[run]
t_end = 1.0
output_interval = 0.0225
checkpoint_interval = 1.0

[wall:bottom]
polyline = -2e-4 0  7e-4 0
slip = no

[wall:top]
polyline = -2e-4 1e-3  7e-4 1e-3
slip = no
velocity = 2.5e-5 0

[block:water]
box = 0 0 5e-4 1e-3
INI
run_case "$T/couette" || exit 1
rc=0
"$ANALYZE" profile "$T/couette/run" --ref "$REF/morris1997_couette_startup.csv" \
    --column u_t0.1125s --time 0.1125 --axis y --component x --max-l2 0.025 || rc=1
"$ANALYZE" profile "$T/couette/run" --ref "$REF/morris1997_couette_startup.csv" \
    --column u_steady --time 1.0 --axis y --component x --max-l2 0.012 || rc=1
exit $rc
