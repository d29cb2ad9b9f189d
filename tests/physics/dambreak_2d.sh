#!/bin/bash
# Physics test: 2D dam break on a dry bed, surge-front position against experiments.
# Column a = 1 m wide and 2a high against the left wall of a tank 15a long and 2.5a high (box
# wall, open top), a/dx = 20, default numerics, t_end = 0.7225 s so that T = t sqrt(2 g / a) =
# 3.2, snapshots every 0.01 s. Front = largest x of a fluid particle; Z = x / a. RMS relative
# error of Z over the reference points with T <= 3 below 10 % against each of: Koshizuka & Oka
# (1996) and both Martin & Moyce (1952) n^2 = 2 series (a = 1.125 in and 2.25 in), in
# data/reference/ (copied unchanged from the sources named in each file's header).
set -u
source "$(dirname "$0")/common.bash"

dambreak_case "$T/dambreak" 0.05 <<'INI'
; dambreak_2d (tests/physics/dambreak_2d.sh): 2D dam break, a = 1 m, column a x 2a on a dry bed
; against the left wall of a 15a x 2.5a tank, a/dx = 20, to T = t sqrt(2g/a) = 3.2. Checks the
; surge-front position Z(T) against Koshizuka & Oka 1996 and Martin & Moyce 1952 (n^2 = 2).
[run]
t_end = 0.7225            ; s: T = 0.7225 sqrt(2 * 9.81) = 3.2002
output_interval = 0.01
INI
run_case "$T/dambreak" || exit 1
"$ANALYZE" front "$T/dambreak/run" --a 1 --g 9.81 --tmax 3 --max-err 0.10 \
    --ref "$REF/koshizuka_oka_1996_exp_front.csv" \
    --ref "$REF/martin_moyce_1952_n2_2_a1.125in_front.csv" \
    --ref "$REF/martin_moyce_1952_n2_2_a2.25in_front.csv"
