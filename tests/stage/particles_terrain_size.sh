#!/bin/bash
# Black-box test of spate-particles' refusals before filling a terrain scene (the demo valley):
# a water level above every face of the boundary (nothing holds the water; a level of 1e5 m
# once kept the stage busy for minutes), and a dx that makes more particles than the ids can
# number or than the solver could hold in memory. Each must exit 1 within seconds with an error
# that names the case file and the cause, and leave particles.h5 as it was.
# Run from the repository root: tests/stage/particles_terrain_size.sh
set -u
. "$(dirname "$0")/../lib.bash"
for b in dem extrude perimeter particles; do need_bin _ "$ROOT/bin/spate-$b"; done

# case FILE DX [WATER LINES...]: the demo's terrain, reservoir and dam at dx
case_file() {
    local f=$1 dx=$2
    shift 2
    printf '[domain]\ndim = 3\ndx = %s\n[run]\nt_end = 1\n[terrain]\ndem = %s/data/demo/valley.tif\n[water:reservoir]\npolygons = %s/data/demo/reservoir.geojson\n' \
        "$dx" "$ROOT" "$ROOT" >"$T/$f"
    printf '%s\n' "$@" >>"$T/$f"
    printf '[dam:dam]\npolygons = %s/data/demo/dam.geojson\n' "$ROOT" >>"$T/$f"
}

# front CASE: spate-dem, -extrude, -perimeter in $T
front() {
    (cd "$T" && "$ROOT/bin/spate-dem" --quiet "$1" && "$ROOT/bin/spate-extrude" --quiet "$1" &&
        "$ROOT/bin/spate-perimeter" --quiet "$1") >"$T/front.out" 2>&1 ||
        { echo "particles_terrain_size: front stages failed on $1: $(cat "$T/front.out")"; exit 1; }
}

# refused WHAT CASE WANT...: spate-particles exits 1 within 30 s naming the case and each WANT
refused() {
    local what=$1 ini=$2
    shift 2
    checks=$((checks + 1))
    (cd "$T" && timeout 30 "$ROOT/bin/spate-particles" "$ini" >"$T/out" 2>&1)
    local rc=$?
    [ $rc -ne 124 ] || fail "$what: still running after 30 s"
    [ $rc -eq 1 ] || fail "$what: exit $rc, expected 1: $(cat "$T/out")"
    for want in "$ini" "$@"; do
        grep -qF -- "$want" "$T/out" || fail "$what: message lacks '$want': $(cat "$T/out")"
    done
    cmp -s "$T/particles.h5" "$T/particles.ref" || fail "$what: particles.h5 changed"
}

# a good run first: its particles.h5 is the file the refusals must leave alone
case_file good.ini 2
front good.ini
(cd "$T" && "$ROOT/bin/spate-particles" --quiet good.ini) || fail "good case: spate-particles failed"
cp "$T/particles.h5" "$T/particles.ref"

case_file high.ini 2 "level = 1e5"
front high.ini
refused "level 1e5 m" high.ini "water body reservoir" "level 100000 m" "above the highest point of the boundary"

front good.ini
case_file ids.ini 0.02
refused "dx 0.02 m (ids)" ids.ini "particles at dx = 0.02 m" "more than the particle ids can number"
case_file mem.ini 0.03
refused "dx 0.03 m (memory)" mem.ini "particles at dx = 0.03 m" "the solver needs about" "GB, more than this machine's"

finish particles_terrain_size
