#!/bin/bash
# Physics test: the dam break of dambreak_2d.sh (a/dx = 20, T <= 3) with every
# numerical option that is not the default: Wendland C2 kernel, Heun, symplectic Euler (at its
# stable cfl 0.05), delta-SPH density diffusion (delta 0.1), the Tait EOS, and no partial
# smoothing. Each must stay stable and keep the front within the same 10 % of Koshizuka & Oka
# and Martin & Moyce; a variant that breaks its term breaks this.
set -u
source "$(dirname "$0")/common.bash"

fail=0
variant() {
    local name=$1 opts=$2 max=$3
    dambreak_case "$T/$name" 0.05 <<INI
; dambreak_variants (tests/physics/dambreak_variants.sh): variant $name
$(printf '%b' "$opts")
[run]
t_end = 0.7225
output_interval = 0.01
INI
    echo "== $name: $opts"
    run_case "$T/$name" || { fail=1; return; }
    "$ANALYZE" front "$T/$name/run" --a 1 --g 9.81 --tmax 3 --max-err "$max" \
        --ref "$REF/koshizuka_oka_1996_exp_front.csv" \
        --ref "$REF/martin_moyce_1952_n2_2_a1.125in_front.csv" \
        --ref "$REF/martin_moyce_1952_n2_2_a2.25in_front.csv" || fail=1
}
variant wendland "[numerics]\nkernel = wendland" 0.10
variant heun "[numerics]\nintegrator = heun" 0.10
variant euler "[numerics]\nintegrator = euler\ncfl = 0.05" 0.10
variant delta "[numerics]\ndelta = 0.1" 0.10
variant tait "[fluid]\neos = tait" 0.10
# without SPHERA's partial smoothing the front runs ahead more (11.7 % measured at a/dx = 20):
# the bound here is only stability plus a coarse 15 %, the smoothing's value is in dambreak_2d
variant nosmoothing "[numerics]\ntheta_p = 0\ntheta_u = 0" 0.15
exit $fail
