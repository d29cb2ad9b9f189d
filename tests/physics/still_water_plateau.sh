#!/bin/bash
# Physics test (the small version of the still-water bench case, bench/still.py): still water
# in a 2D tank settles on a plateau, it does not grow. Tank 1 m wide, 0.8 m high (box wall,
# open top), water H = 0.5 m deep, dx = 0.02 m, default numerics, 6 s, a snapshot every 0.2 s.
# Per snapshot (read with h5dump, summed with awk):
#   E(t)  = RMS of (p - rho0 g (H - y)) / (rho0 g H) over the particles with y < H - 3 dx,
#   KE(t) = sum m |v|^2 / 2 / (M g H), M the total mass.
# Over the last half (t >= 3 s) a least-squares line E = a + b t is fitted; the relative trend
# b (t_end/2) / mean(E) must be <= 0.2 (the criterion of bench/still.py).
# The kinetic energy is judged against an absolute bound instead: KE/(MgH) must stay below 1e-5
# over the whole last half. At rest KE is numerical noise of order 1e-8 that rises and falls
# (measured: 2.5e-8 at t = 3 s, 9.1e-8 at 6 s; the bench's 20 s run peaks at 4.3e-7 near 7.5 s
# and is back at 1.6e-8 at 20 s), so a relative trend on it flags noise; what must not happen is
# growth to a visible flow. 1e-5 is a speed of about 0.005 sqrt(gH), four times below the
# issue's still-water limit of 0.02 sqrt(gH), and 23 times above the largest noise measured.
# Measured here (dx = 0.02, 6 s): E mean 0.55 % over the last half, trend -0.26; KE max 9.1e-8.
set -u
source "$(dirname "$0")/common.bash"

H=0.5
DX=0.02
TEND=6
TREND_MAX=0.2
KE_MAX=1e-5
still_tank_case "$T/plateau" 0.02 <<'INI'
; still_water_plateau (tests/physics/still_water_plateau.sh): hydrostatic rest in a 2D tank,
; 1 m x 0.8 m, water 0.5 m deep, 6 s. Checks that the pressure error and the kinetic energy do not
; grow over the second half of the run.
[run]
t_end = 6
output_interval = 0.2
checkpoint_interval = 6
INI
run_case "$T/plateau" || exit 1
command -v h5dump >/dev/null || {
    echo "still_water_plateau: h5dump not found (Debian package hdf5-tools)"
    exit 1
}

# one line per snapshot: t E KE/(MgH)
for f in "$T"/plateau/run/snap_*.h5; do
    h5dump -y -w 0 -m '%.17g' -a /time -d /particles/y -d /particles/p -d /particles/vx \
        -d /particles/vy -d /particles/mass "$f" |
        awk -v H="$H" -v dx="$DX" -v g=9.81 -v rho0=1000 '
        /^ *ATTRIBUTE "time"/ { cur = "t"; n = 0; next }
        /^ *DATASET "\/particles\// { cur = $2; gsub(/"|\/particles\//, "", cur); n = 0; next }
        /^ *DATA \{/ { indata = 1; next }
        /^ *\}/ { indata = 0; next }
        indata { v = $1; sub(/,$/, "", v); a[cur, n++] = v; cnt[cur] = n }
        END {
            np = cnt["p"]
            if (np == 0 || cnt["y"] != np || cnt["vx"] != np || cnt["vy"] != np || cnt["mass"] != np) {
                print "bad snapshot" > "/dev/stderr"; exit 1
            }
            s2 = 0; nd = 0; ke = 0; M = 0
            for (i = 0; i < np; i++) {
                y = a["y", i]; m = a["mass", i]
                ke += 0.5 * m * (a["vx", i] ^ 2 + a["vy", i] ^ 2)
                M += m
                if (y < H - 3 * dx) {
                    e = (a["p", i] - rho0 * g * (H - y)) / (rho0 * g * H)
                    s2 += e * e; nd++
                }
            }
            printf "%.6f %.9g %.9g\n", a["t", 0], sqrt(s2 / nd), ke / (M * g * H)
        }' || exit 1
done >"$T/hist.txt"

awk -v tend="$TEND" -v tmax="$TREND_MAX" -v kemax="$KE_MAX" '
    { t[NR] = $1; q1[NR] = $2; q2[NR] = $3 }
    END {
        printf "still_water_plateau: %d snapshots\n  %8s %14s %14s\n", NR, "t (s)", "RMS p err", "KE/(MgH)"
        for (i = 1; i <= NR; i++) if ((i - 1) % 3 == 0 || i == NR) printf "  %8.2f %14.6g %14.6g\n", t[i], q1[i], q2[i]
        if (NR < 10 || t[NR] < tend - 1e-6) { print "  FAIL: the run did not reach t_end"; exit 1 }
        fail = 0
        kelast = 0
        for (i = 1; i <= NR; i++) if (t[i] >= 0.5 * tend - 1e-9 && q2[i] > kelast) kelast = q2[i]
        printf "  KE/(MgH)     last half: max %.4g (limit %g)\n", kelast, kemax
        if (!(kelast < kemax)) { print "  FAIL: the kinetic energy grew to a visible flow"; fail = 1 }
        for (k = 1; k <= 1; k++) {
            n = 0; st = 0; sq = 0; stt = 0; stq = 0
            for (i = 1; i <= NR; i++) {
                if (t[i] < 0.5 * tend - 1e-9) continue
                q = (k == 1 ? q1[i] : q2[i])
                n++; st += t[i]; sq += q; stt += t[i] * t[i]; stq += t[i] * q
            }
            b = (n * stq - st * sq) / (n * stt - st * st)
            mean = sq / n
            rel = b * 0.5 * tend / mean
            name = (k == 1 ? "RMS p error" : "KE/(MgH)")
            printf "  %-12s last half (%d snapshots): mean %.4g, slope %.4g /s, relative trend %+.4f (limit %g)\n", name, n, mean, b, rel, tmax
            if (!(mean > 0) || !(rel <= tmax)) { printf "  FAIL: %s grows over the last half\n", name; fail = 1 }
        }
        print "still_water_plateau: " (fail ? "FAIL" : "pass")
        exit fail
    }' "$T/hist.txt"
