#!/bin/bash
# Black-box test of spate-perimeter's [structure:NAME] meshes (ASCII PLY and OBJ written here):
# a cube with 3 flipped triangles is repaired (report: 3 flipped, stored volume +1 m3) and placed
# at UTM-sized coordinates to well under a millimetre; an open cube warns; empty, non-mesh,
# missing and misplaced meshes are errors that leave boundary.h5 unchanged.
# Run from the repository root: tests/stage/perimeter_structures.sh
. "$(dirname "$0")/perimeter_common.bash"

# 6 x 6 cells of 250 m from (499000, 4999000): origin 499000 4999000 0, flat at 95 m
rows=()
for r in $(seq 6); do rows+=("95 95 95 95 95 95"); done
dem plain 6 6 499000 4999000 250 "${rows[@]}"
case_file base.ini plain
terrain base.ini terrain.h5

# struct_case FILE MESH [KEY = VALUE...]: the plain case with one structure at 500000 5000000 100
struct_case() {
    local f=$1 m=$2
    shift 2
    case_file "$f" plain "[structure:cube]" "mesh = $m" "position = 500000 5000000 100" "$@"
}

# the repaired cube
checks=$((checks + 1))
cube_ply "$T/cube.ply" "1 6 11" ""
struct_case cube.ini cube.ply "slip = no"
run_perim --terrain terrain.h5 --report cube.txt cube.ini
[ $rc -eq 0 ] || fail "cube: exit $rc: $(cat "$T/out")"
for want in "12 faces read" "0 degenerate removed" "0 duplicates removed" "3 flipped" "0 open edges" \
    "1 shells" "volume 1 m3" "12 faces stored"; do
    grep -qF "$want" "$T/cube.txt" || fail "cube: report lacks '$want': $(cat "$T/cube.txt")"
done
vol=$(group_volume "$T/boundary.h5" 2)
awk -v v="$vol" 'BEGIN { exit !(v > 0.999999 && v < 1.000001) }' || fail "cube: stored volume $vol, expected +1"
h5dump -a /inputs "$T/boundary.h5" | grep -q "structure:cube sha=" || fail "cube: inputs lack the mesh"
# placement: local = map - origin, exact to 1e-6 m: x, y in {1000, 1001}, z in {100, 101}
values "$T/boundary.h5" /boundary/vertices | paste - - - | awk '$3 >= 99 {
        n++; for (d = 1; d <= 3; d++) { lo = d < 3 ? 1000 : 100; e = $d - lo; if (e > 0.5) e -= 1
            if (e < 0) e = -e; if (e > 1e-6) bad++ } }
    END { exit !(n == 8 && !bad) }' || fail "cube: vertices not at 1000..1001, 1000..1001, 100..101 (local)"
# slip of the structure faces: no slip (1); terrain free (0)
paste <(values "$T/boundary.h5" /boundary/group) <(values "$T/boundary.h5" /boundary/slip) |
    awk '($1 == 2) != ($2 == 1) { bad++ } END { exit bad > 0 }' || fail "cube: slip not per structure"
ls "$T"/*.tmp >/dev/null 2>&1 && fail "cube: left tmp files"

# an OBJ cube of quads (triangulated by Assimp), rotated and scaled
checks=$((checks + 1))
printf 'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n' >"$T/box.obj"
printf 'f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n' >>"$T/box.obj"
struct_case box.ini box.obj "rotation = 30" "scale = 2"
run_perim --terrain terrain.h5 --output box_b.h5 --report box.txt box.ini
[ $rc -eq 0 ] || fail "obj: exit $rc: $(cat "$T/out")"
grep -qF "12 faces read" "$T/box.txt" || fail "obj: not 12 triangles: $(cat "$T/box.txt")"
vol=$(group_volume "$T/box_b.h5" 2)
awk -v v="$vol" 'BEGIN { exit !(v > 7.99999 && v < 8.00001) }' || fail "obj: stored volume $vol, expected +8"

# an open cube (one square side missing): a warning, orientation still consistent
checks=$((checks + 1))
cube_ply "$T/open.ply" "4" "2 3"
struct_case open.ini open.ply
run_perim --terrain terrain.h5 --output open_b.h5 --report open.txt open.ini
[ $rc -eq 0 ] || fail "open: exit $rc: $(cat "$T/out")"
grep -q "warning.*open.*4 edges" "$T/out" || fail "open: no open-edge warning: $(cat "$T/out")"
grep -qF "1 flipped" "$T/open.txt" || fail "open: not 1 flipped: $(cat "$T/open.txt")"

# a mesh drawn in map coordinates: Assimp's single precision is a warning
checks=$((checks + 1))
cube_ply "$T/map.ply" "" ""
sed -i 's/^\([01]\) \([01]\) \([01]\)$/50000\1 500000\2 10\3/' "$T/map.ply"
case_file map.ini plain "[structure:map]" "mesh = map.ply"
run_perim --terrain terrain.h5 --output map_b.h5 map.ini
[ $rc -eq 0 ] || fail "map coordinates: exit $rc: $(cat "$T/out")"
grep -q "warning.*single precision" "$T/out" || fail "map coordinates: no precision warning: $(cat "$T/out")"
vol=$(group_volume "$T/map_b.h5" 2)
awk -v v="$vol" 'BEGIN { exit !(v > 0.999999 && v < 1.000001) }' || fail "map coordinates: volume $vol"

# bad meshes: exit 1, the error names the mesh, boundary.h5 unchanged, no tmp files
cp "$T/boundary.h5" "$T/boundary.ref"
bad() {
    local what=$1 ini=$2
    shift 2
    checks=$((checks + 1))
    run_perim --terrain terrain.h5 "$ini"
    [ $rc -ne 124 ] || fail "$what: still running after ${SPATE_TIMEOUT}s"
    [ $rc -eq 1 ] || fail "$what: exit $rc, expected 1: $(cat "$T/out")"
    grep -q "error" "$T/out" || fail "$what: no error message"
    for want in "$@"; do
        grep -qF -- "$want" "$T/out" || fail "$what: message lacks '$want': $(cat "$T/out")"
    done
    cmp -s "$T/boundary.h5" "$T/boundary.ref" || fail "$what: boundary.h5 changed"
    ls "$T"/*.tmp >/dev/null 2>&1 && fail "$what: left tmp files: $(ls "$T"/*.tmp)"
}
printf 'ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n' >"$T/empty.ply"
struct_case empty.ini empty.ply
bad "empty PLY" empty.ini "[structure:cube]" "empty.ply"
printf 'this is not a mesh\n' >"$T/junk.ply"
struct_case junk.ini junk.ply
bad "non-mesh file" junk.ini "[structure:cube]" "junk.ply" "cannot read the mesh"
struct_case missing.ini nothere.ply
bad "missing mesh" missing.ini "nothere.ply" "cannot read the mesh"
case_file far.ini plain "[structure:cube]" "mesh = cube.ply" "position = 600000 5000000 100"
bad "outside the terrain" far.ini "[structure:cube]" "outside the terrain"
# a scale that throws the vertices far past any terrain (once "12 degenerate")
struct_case huge.ini cube.ply "scale = 1e308"
bad "scale 1e308" huge.ini "[structure:cube]" "once placed (scale 1e+308" "no terrain is there"
# the same structure twice (its faces would count twice)
case_file twice.ini plain "[structure:a]" "mesh = cube.ply" "position = 500000 5000000 100" \
    "[structure:b]" "mesh = cube.ply" "position = 500000 5000000 100"
bad "structure twice" twice.ini "[structure:b] repeats [structure:a]"
# a face naming vertex 99 of 8 (the first and the last face; the last was a SIGSEGV in mesh_weld)
for face in "0 2 1" "3 4 7"; do
    cube_ply "$T/index.ply" "" ""
    sed -i "s/^3 $face\$/3 ${face% *} 99/" "$T/index.ply"
    struct_case index.ini index.ply
    bad "face $face index out of range" index.ini "[structure:cube]" "index.ply" "cannot read the mesh" "is out of range"
done
# a vertex that is not a number
cube_ply "$T/nan.ply" "" ""
sed -i 's/^1 1 1$/1 nan 1/' "$T/nan.ply"
struct_case nan.ini nan.ply
bad "NaN vertex" nan.ini "[structure:cube]" "nan.ply" "vertex 6 is not a finite number"
# a header cut short (Assimp's PLY reader looped forever on it)
printf 'ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nend_hea' >"$T/cut.ply"
struct_case cut.ini cut.ply
SPATE_TIMEOUT=20 bad "truncated PLY header" cut.ini "[structure:cube]" "cut.ply" "no end_header line"

finish perimeter_structures
