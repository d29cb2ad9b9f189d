#!/bin/bash
# The ParaView index run/particles.xdmf: one timestep per snapshot, with the right times, and
# every HDF5 dataset it names exists in the named file with the stated length.
set -u
source "$(dirname "$0")/../lib.bash"
cd "$T" || exit 1
small_tank_case case.ini 0.1
"$ROOT/bin/spate-particles" --quiet case.ini || exit 1
"$ROOT/bin/spate-solve" --quiet case.ini || exit 1
x=run/particles.xdmf
fail=0
nsnap=$(ls run/snap_*.h5 | wc -l)
ngrid=$(grep -c '<Grid Name="t' "$x")
[ "$nsnap" -eq 5 ] || { echo "expected 5 snapshots (t = 0 .. 0.1 every 0.025), found $nsnap"; fail=1; }
[ "$ngrid" -eq "$nsnap" ] || { echo "$x lists $ngrid timesteps for $nsnap snapshots"; fail=1; }
times=$(grep -o '<Time Value="[^"]*"' "$x" | sed 's/.*="//; s/"//' | tr '\n' ' ')
[ "$times" = "0 0.025 0.05 0.075 0.1 " ] || { echo "times in $x: '$times'"; fail=1; }
# every DataItem: Dimensions="N" ... >file.h5:/path<
while read -r n ref; do
    f=${ref%%:*}
    d=${ref#*:}
    got=$(h5ls "run/$f$d" 2>/dev/null | grep -o '{[0-9]*}' | tr -d '{}')
    if [ "$got" != "$n" ]; then
        echo "$x: $ref: dataset of $n expected, h5ls says '${got:-missing}'"
        fail=1
    fi
done < <(grep -o 'Dimensions="[0-9]*"[^>]*Format="HDF">[^<]*' "$x" | sed 's/Dimensions="\([0-9]*\)".*>\(.*\)/\1 \2/')
refs=$(grep -c 'Format="HDF"' "$x")
[ "$refs" -eq $((nsnap * 10)) ] || { echo "expected 10 datasets per timestep, found $refs in all"; fail=1; }
[ "$fail" -eq 0 ] && echo "xdmf ok: $ngrid timesteps, $refs dataset references checked"
exit $fail
