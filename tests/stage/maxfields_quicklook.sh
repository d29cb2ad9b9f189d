#!/bin/bash
# spate-maxfields' PNG quicklooks on the helper's grids (tests/stage/maxfields_mkgrids.c: 6 x 4
# cells of 10 m in EPSG:32632, terrain z = 100 + column, no terrain at column 0 row 0): for each
# of the four looks a framed PNG with text, and a map PNG whose world file and .aux.xml put it
# exactly on the GeoTIFF; the map's pixels are gdaldem's hillshade (mapped to 150..235 grey)
# where nothing is drawn, transparent without terrain, and the colour table's colours at 80 %
# opacity over the hillshade; the map's files are written and renamed with the rest.
#   tests/stage/maxfields_quicklook.sh   (KEEP=1 keeps the scratch folder)
source "$(dirname "$0")/maxfields_common.bash"
need_tools gdaldem

"$MK" "$T/grids.h5" || { echo "maxfields_quicklook: helper failed"; exit 1; }
O=$T/out
"$BIN" --quiet --grids "$T/grids.h5" --outdir "$O" >"$T/log" 2>&1 ||
    { echo "FAIL: run failed: $(cat "$T/log")"; exit 1; }
LOOKS="max_depth max_speed arrival_time hazard_class"

# ---- every look: the framed PNG, the map PNG, its .aux.xml and its world file
for f in $LOOKS; do
    checks=$((checks + 1))
    for s in .png _map.png _map.png.aux.xml _map.pgw; do
        [ -s "$O/$f$s" ] || fail "$f$s not written"
    done
done
ls "$O"/*.tmp* >/dev/null 2>&1 && fail "tmp files left: $(ls "$O"/*.tmp*)"

# ---- the map lies on the raster: size, pixel size and corners equal the GeoTIFF's, read through
# the .aux.xml (with the CRS) and through the world file alone
corners() {
    gdalinfo "$1" 2>&1 | sed -n 's/^\(Size is.*\|Pixel Size.*\|Upper Left *([^)]*)\|Lower Right *([^)]*)\).*/\1/p'
}
for f in $LOOKS; do
    checks=$((checks + 1))
    ref=$(corners "$O/$f.tif")
    [ "$(corners "$O/${f}_map.png")" = "$ref" ] ||
        fail "${f}_map.png: extent $(corners "$O/${f}_map.png") is not the raster's $ref"
    info=$(gdalinfo "$O/${f}_map.png" 2>&1)
    for want in 'PROJCRS["WGS 84 / UTM zone 32N"' "Band 4 Block=6x1 Type=Byte, ColorInterp=Alpha"; do
        case $info in *"$want"*) ;; *) fail "${f}_map.png: gdalinfo lacks '$want'" ;; esac
    done
    mkdir -p "$T/wld/$f"
    cp "$O/${f}_map.png" "$O/${f}_map.pgw" "$T/wld/$f/"
    [ "$(corners "$T/wld/$f/${f}_map.png")" = "$ref" ] ||
        fail "${f}_map.pgw alone: extent $(corners "$T/wld/$f/${f}_map.png") is not $ref"
done
checks=$((checks + 1))
[ "$(tr -s ' \n' ' ' <"$O/max_depth_map.pgw")" = \
    "10.0000000000 0.0000000000 0.0000000000 -10.0000000000 500005.0000000000 5000035.0000000000 " ] ||
    fail "max_depth_map.pgw: $(cat "$O/max_depth_map.pgw")"

# ---- the map's pixels, against gdaldem's own hillshade of the terrain
{
    printf 'ncols 6\nnrows 4\nxllcorner 500000\nyllcorner 5000000\ncellsize 10\nNODATA_value -9999\n'
    for r in 0 1 2 3; do
        for c in 0 1 2 3 4 5; do
            if [ $r$c = 00 ]; then printf -- '-9999 '; else printf '%d ' $((100 + c)); fi
        done
        echo
    done
} >"$T/dem.asc"
gdaldem hillshade -q -compute_edges "$T/dem.asc" "$T/hs.tif" || fail "gdaldem hillshade failed"
# pixel FILE COL ROW: "R G B A"
pixel() { gdallocationinfo -valonly "$1" "$2" "$3" 2>&1 | tr '\n' ' ' | sed 's/ $//'; }
# ground COL ROW: the map's grey of the hillshade there, "G G G 255"
ground() {
    local g
    g=$(awk -v h="$(val "$T/hs.tif" "$1" "$2")" 'BEGIN { printf "%d", 150 + int((85 * (h - 1) + 127) / 254) }')
    echo "$g $g $g 255"
}
# over R G B COL ROW: the colour at 80 % over the ground there
over() {
    local g
    g=$(ground "$4" "$5")
    awk -v r="$1" -v gr="$2" -v b="$3" -v g="${g%% *}" \
        'function m(c) { return int(0.8 * c + 0.2 * g + 0.5) } BEGIN { print m(r), m(gr), m(b), 255 }'
}
# same A B: the pixels equal within 1 per band
same() { awk -v a="$1" -v b="$2" 'BEGIN { n = split(a, x, " "); split(b, y, " ");
    for (i = 1; i <= n; i++) { d = x[i] - y[i]; if (d > 1 || d < -1) exit 1 }; exit n != 4 }'; }
check_px() { # FILE COL ROW WANT WHAT
    local got
    got=$(pixel "$O/$1" "$2" "$3")
    same "$got" "$4" || fail "$1 ($2, $3) $5: $got, expected $4"
}
checks=$((checks + 1))
for f in $LOOKS; do
    [ "$(pixel "$O/${f}_map.png" 0 0 | awk '{ print $4 }')" = 0 ] || fail "${f}_map.png: no-terrain cell not transparent"
done
check_px max_depth_map.png 0 3 "$(ground 0 3)" "never wet: the hillshade"
check_px max_depth_map.png 5 3 "$(ground 5 3)" "dry: the hillshade"
check_px arrival_time_map.png 0 3 "$(ground 0 3)" "never reached: the hillshade"
check_px hazard_class_map.png 0 3 "$(ground 0 3)" "class 0: the hillshade"
check_px max_depth_map.png 3 2 "$(over 8 48 107 3 2)" "max 1.5 m: the ramp's last colour"
check_px max_depth_map.png 0 1 "$(over 222 235 247 0 1)" "min 0.15 m: the ramp's first colour"
check_px hazard_class_map.png 3 2 "$(over 128 0 38 3 2)" "extreme"
check_px hazard_class_map.png 1 1 "$(over 240 59 32 1 1)" "significant"

# ---- the framed quicklook: its title in ink above the map (whose frame starts at row 43)
for f in $LOOKS; do
    checks=$((checks + 1))
    w=$(gdalinfo "$O/$f.png" 2>&1 | sed -n 's/^Size is \([0-9]*\), .*/\1/p')
    gdal_translate -q -b 1 -srcwin 0 0 "${w:-1}" 40 "$O/$f.png" "$T/title.tif" 2>/dev/null
    lo=$(gdalinfo -mm "$T/title.tif" 2>/dev/null | sed -n 's/.*Computed Min\/Max=\([0-9.]*\),.*/\1/p')
    awk -v m="${lo:-255}" 'BEGIN { exit !(m < 60) }' || fail "$f.png: no title text (darkest red ${lo:-?})"
done

# ---- the map's files are outputs like the rest: a name taken by a folder fails the run and
# leaves every output as it was
checks=$((checks + 1))
cp -a "$O" "$T/busy"
rm -f "$T/busy/max_depth_map.pgw"
mkdir "$T/busy/max_depth_map.pgw"
cp -a "$T/busy" "$T/busy.ref"
"$BIN" --grids "$T/grids.h5" --outdir "$T/busy" >"$T/out.txt" 2>&1
rc=$?
[ $rc -eq 1 ] || fail "world file name taken by a folder: exit $rc, expected 1"
grep -qF "max_depth_map.pgw" "$T/out.txt" || fail "busy: message does not name max_depth_map.pgw: $(cat "$T/out.txt")"
ls "$T/busy"/*.tmp* >/dev/null 2>&1 && fail "busy: tmp files left: $(ls "$T/busy"/*.tmp*)"
diff -r "$T/busy" "$T/busy.ref" >/dev/null || fail "busy: outputs changed: $(diff -rq "$T/busy" "$T/busy.ref")"

# ---- --no-png writes no map either
checks=$((checks + 1))
"$BIN" --quiet --grids "$T/grids.h5" --outdir "$T/nopng" --no-png || fail "--no-png run failed"
ls "$T/nopng"/*_map* >/dev/null 2>&1 && fail "--no-png wrote maps: $(ls "$T/nopng"/*_map*)"

finish maxfields_quicklook
