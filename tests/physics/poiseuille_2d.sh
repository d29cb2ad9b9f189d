#!/bin/bash
# Physics test: start-up plane Poiseuille flow, Morris, Fox & Zhu (1997) parameters.
# Channel L = 1e-3 m between no-slip SA walls (polylines at y = 0 and y = L, reaching past the
# periodic range x in [0, 2.5e-4)), nu = 1e-6 m2/s, body force F = 2e-4 m/s2 along x, rho0 =
# 1000, c0 = 2.5e-4 m/s, no gravity, no artificial viscosity, no partial smoothing, dx = L/40.
# Velocity-profile L2 error sqrt(sum (u - u_ref(y))^2 / sum u_ref(y)^2) below 5 % at t = 0.1125 s
# (series solution, column u_t0.1125s of data/reference/morris1997_poiseuille_startup.csv) and at
# t = 1.0 s against the steady profile (column u_steady): at t = 1.0 s = one viscous time L^2/nu
# the flow has reached its steady state to well within the tolerance (by the series solution
# 99.995 % at the centre line, u_t1s = 2.499867e-5 vs u_steady = 2.5e-5, L2 distance of the two
# columns 5e-5: the slowest mode decays as
# exp(-pi^2 nu t / L^2) = 5e-5), so the steady profile is the reference there.
set -u
source "$(dirname "$0")/common.bash"

# dx = L / 40, F along x, both walls fixed
morris_channel_case "$T/poiseuille" 2.5e-5 2.5e-4 -1e-4 3.5e-4 "2e-4 0" "0 0" <<'INI'
; poiseuille_2d (tests/physics/poiseuille_2d.sh): start-up Poiseuille flow of Morris 1997,
; L = 1 mm, nu = 1e-6, F = 2e-4 m/s2, periodic in x, no-slip walls. Checks the laminar
; (Morris) viscosity, no-slip SA walls and periodicity against the series solution.
[run]
t_end = 1.0
output_interval = 0.0225
INI
run_case "$T/poiseuille" || exit 1
morris_profiles "$T/poiseuille/run" "$REF/morris1997_poiseuille_startup.csv" 0.05 0.05
