#!/bin/bash
# The ParaView indexes: run/particles.xdmf has one timestep per snapshot, with the right times,
# and run/boundary.xdmf the faces of boundary.h5; every HDF5 dataset they name exists in the
# named file with the stated shape, and the boundary's Mixed topology has one cell per face.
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
# every DataItem of X (Dimensions="N" or "N M" ... >file.h5:/path<, the file relative to run/)
# names an existing dataset of that shape; prints the number of references checked
check_refs() {
    local x=$1 n ref f d got k=0
    while IFS='|' read -r n ref; do
        k=$((k + 1))
        f=${ref%%:*}
        d=${ref#*:}
        got=$(h5ls "run/$f$d" 2>/dev/null | grep -o '{[0-9, ]*}' | tr -d '{}' | tr -d ,)
        if [ "$got" != "$n" ]; then
            echo "$x: $ref: dataset of $n expected, h5ls says '${got:-missing}'" >&2
            fail=1
        fi
    done < <(grep -o 'Dimensions="[0-9 ]*"[^>]*Format="HDF">[^<]*' "$x" |
             sed 's/Dimensions="\([0-9 ]*\)".*>\(.*\)/\1|\2/')
    echo "$k"
}
refs=$(check_refs "$x")
[ "$refs" -eq $((nsnap * 10)) ] || { echo "expected 10 datasets per timestep, found $refs in all"; fail=1; }
grep -q '<Information Name="origin" Value="0 0 0"/>' "$x" || { echo "$x: no origin 0 0 0"; fail=1; }

# the frontiers: run/boundary.xdmf names ../boundary.h5's faces as a Mixed topology of
# NumberOfElements faces whose cell codes and vertex counts add up to the array's length
b=run/boundary.xdmf
[ -s "$b" ] || { echo "$b not written"; exit 1; }
brefs=$(check_refs "$b")
[ "$brefs" -eq 5 ] || { echo "$b: expected 5 dataset references, found $brefs"; fail=1; }
grep -q '>../boundary.h5:/boundary/xdmf_topology<' "$b" || { echo "$b: topology not ../boundary.h5"; fail=1; }
nf=$(h5ls boundary.h5/boundary/faces | grep -o '{[0-9]*' | tr -d '{')
grep -q "TopologyType=\"Mixed\" NumberOfElements=\"$nf\"" "$b" ||
    { echo "$b: Mixed topology of $nf faces expected"; fail=1; }
# walk the Mixed array: 4 = triangle (3 indices), 5 = quad (4), 2 = polyline (count, indices)
walk=$(h5dump -d /boundary/xdmf_topology -y -w 0 boundary.h5 | sed -n '/DATA {/,/}/p' | tr -dc '0-9,\n -' |
       tr ',' '\n' | awk 'NF { v[n++] = $1 } END {
           i = 0; c = 0; bad = 0
           while (i < n) { t = v[i]; k = (t == 4) ? 3 : (t == 5) ? 4 : (t == 2) ? v[i + 1] : -1
               if (k < 0) { bad = 1; break } i += (t == 2 ? 2 : 1) + k; c++ }
           print (bad || i != n) ? "bad" : c }')
[ "$walk" = "$nf" ] || { echo "$b: the topology array walks to '$walk' cells, not $nf faces"; fail=1; }
[ "$fail" -eq 0 ] && echo "xdmf ok: $ngrid timesteps, $refs dataset references checked; boundary: $nf faces"
exit $fail
