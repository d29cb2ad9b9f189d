# Shared set-up of the spate-perimeter stage tests (tests/stage/perimeter_*.sh); sourced, not run.
# Provides: $BIN, $DEM, $EXTRUDE (absolute), tests/lib.bash ($T, fail, checks/fails counters,
# finish NAME), and helpers for DEMs, case files, PLY meshes and boundary.h5 values.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/../lib.bash"
need_bin BIN "${SPATE_PERIMETER:-./bin/spate-perimeter}"
need_bin DEM "${SPATE_DEM:-./bin/spate-dem}"
need_bin EXTRUDE "${SPATE_EXTRUDE:-./bin/spate-extrude}"
need_tools gdal_translate h5dump

# dem NAME NCOLS NROWS XLL YLL CELL ROWS...: $T/NAME.tif (EPSG:32632) from an ESRI ASCII grid,
# one string per row (north first), NODATA -9999
dem() {
    local n=$1 nc=$2 nr=$3 x=$4 y=$5 c=$6
    shift 6
    { printf 'ncols %s\nnrows %s\nxllcorner %s\nyllcorner %s\ncellsize %s\nNODATA_value -9999\n' \
        "$nc" "$nr" "$x" "$y" "$c"; printf '%s\n' "$@"; } >"$T/$n.asc"
    gdal_translate -q -a_srs EPSG:32632 "$T/$n.asc" "$T/$n.tif"
}

# case_file FILE DEMNAME LINES...: a 3D case (dx 1) on $T/DEMNAME.tif, holes left as NODATA,
# with the given extra lines
case_file() {
    local f=$1 d=$2
    shift 2
    { printf '[domain]\ndim = 3\ndx = 1\n[run]\nt_end = 1\n[terrain]\ndem = %s.tif\nfill_distance = 0\n' "$d"
      printf '%s\n' "$@"; } >"$T/$f"
}

# terrain CASE OUT: spate-dem in $T -> $T/OUT
terrain() {
    (cd "$T" && "$DEM" --quiet --output "$2" "$1" >"$T/dem.out" 2>&1) ||
        { echo "spate-dem failed: $(cat "$T/dem.out")"; exit 1; }
}

# run_perim ARGS...: the stage in $T, stopped after $SPATE_TIMEOUT s (default 300; status 124);
# output in $T/out, status in $rc
run_perim() {
    (cd "$T" && timeout "${SPATE_TIMEOUT:-300}" "$BIN" "$@" >"$T/out" 2>&1)
    rc=$?
}

# terrain_num FILE PATTERN: the number just before PATTERN on the report's terrain line, e.g. "faces ("
terrain_num() {
    sed -n "s/.*terrain: .*[^0-9]\([0-9][0-9]*\) $2.*/\1/p" "$1" | head -1
}

# cube_ply FILE FLIPPED SKIPPED: ASCII PLY of the unit cube as 12 outward triangles; the
# triangles listed (0-based, space-separated) in FLIPPED are reversed, those in SKIPPED left out
cube_ply() {
    awk -v flip=" $2 " -v skip=" $3 " 'BEGIN {
        split("0 2 1,0 3 2,4 5 6,4 6 7,0 1 5,0 5 4,1 2 6,1 6 5,2 3 7,2 7 6,3 0 4,3 4 7", tri, ",")
        n = 0
        for (i = 1; i <= 12; i++) if (index(skip, " " (i - 1) " ") == 0) n++
        print "ply"; print "format ascii 1.0"; print "comment unit cube"
        print "element vertex 8"; print "property float x"; print "property float y"
        print "property float z"; print "element face " n
        print "property list uchar int vertex_indices"; print "end_header"
        print "0 0 0"; print "1 0 0"; print "1 1 0"; print "0 1 0"
        print "0 0 1"; print "1 0 1"; print "1 1 1"; print "0 1 1"
        for (i = 1; i <= 12; i++) {
            if (index(skip, " " (i - 1) " ")) continue
            split(tri[i], v, " ")
            if (index(flip, " " (i - 1) " ")) print "3", v[1], v[3], v[2]
            else print "3", v[1], v[2], v[3]
        }
    }' >"$1"
}

# group_volume FILE GROUP: signed volume (divergence theorem) of the faces of GROUP in a
# boundary file, relative to their first vertex
group_volume() {
    values "$1" /boundary/vertices >"$T/gv.v"
    values "$1" /boundary/faces >"$T/gv.f"
    values "$1" /boundary/group >"$T/gv.g"
    awk -v g="$2" 'FILENAME ~ /gv.v$/ { v[nv++] = $1; next }
                   FILENAME ~ /gv.f$/ { f[nf++] = $1; next }
                   { grp[ng++] = $1 }
                   END {
                       vol = 0; o = -1
                       for (i = 0; i < ng; i++) {
                           if (grp[i] != g) continue
                           a = f[4 * i]; b = f[4 * i + 1]; c = f[4 * i + 2]
                           if (o < 0) { o = a; ox = v[3 * o]; oy = v[3 * o + 1]; oz = v[3 * o + 2] }
                           ax = v[3*a] - ox; ay = v[3*a+1] - oy; az = v[3*a+2] - oz
                           bx = v[3*b] - ox; by = v[3*b+1] - oy; bz = v[3*b+2] - oz
                           cx = v[3*c] - ox; cy = v[3*c+1] - oy; cz = v[3*c+2] - oz
                           vol += (ax * (by * cz - bz * cy) - ay * (bx * cz - bz * cx) + az * (bx * cy - by * cx)) / 6
                       }
                       printf "%.9f\n", vol
                   }' "$T/gv.v" "$T/gv.f" "$T/gv.g"
}
