# Shared set-up of the spate-damage stage tests (sourced by tests/stage/damage_*.sh, run from
# the repository root). Makes $T (removed on exit unless KEEP=1), builds the grids helper
# (tests/stage/damage_mkgrids.c) against build/libspate.a, and offers:
#   fail MSG               count a failure
#   write_grids FILE       a 4 x 4 grid of 10 m cells (EPSG:32632, north-west corner 500000
#                          5000040) with an hourly depth series 0..15 h:
#                            cell (0,0): 0, 0.1, 0.3, 1.0, 0.2 m at 0..4 h, then dry
#                            cells (1,1), (1,2): 0.6 and 0.3 m at 2 and 3 h, else dry
#                            cell (3,0): no terrain
#                          max_depth: 1.0 at (0,0), 0.6 at (1,1), 0.3 at (1,2), 0 elsewhere
#   feature NAME PROPS X0 Y0 X1 Y1   one GeoJSON feature (a rectangle), for collection
#   collection FILE FEATURE...       a GeoJSON file in EPSG:32632
#   write_case FILE [KEY = VALUE]... a case with [terrain] and [damage] and the given keys
#   run_damage ARGS...     runs the stage in $T; output in $T/out, exit status in $rc
#   plain_csv FILE HEADER  FILE is a plain table: its first line is HEADER (no comment line),
#                          every column name is lower case with its unit, every row has as many
#                          fields as the header (the tests' texts hold no quoted comma)
#   stored_qml GPKG LAYER  the styleQML of LAYER in the layer_styles table of GPKG, on stdout
#   finish NAME            (and $T, checks, fails: tests/lib.bash)
set -u
source "$(dirname "${BASH_SOURCE[0]}")/../lib.bash"
need_bin BIN "${SPATE_DAMAGE:-./bin/spate-damage}"
need_tools ogrinfo xmllint
build_helper "$ROOT/tests/stage/damage_mkgrids.c" "$T/mkgrids"

write_grids() {
    {
        echo "size 4 4"
        echo "gt 500000 10 5000040 10"
        echo "nodata 3 0"
        echo "max_depth 1.0 0 0 0  0 0.6 0.3 0  0 0 0 0  0 0 0 0"
        local h a b c
        for h in $(seq 0 15); do
            case $h in 1) a=0.1 ;; 2) a=0.3 ;; 3) a=1.0 ;; 4) a=0.2 ;; *) a=0 ;; esac
            case $h in 2 | 3) b=0.6 c=0.3 ;; *) b=0 c=0 ;; esac
            echo "series $((h * 3600)) $a 0 0 0  0 $b $c 0  0 0 0 0  0 0 0 0"
        done
    } | "$T/mkgrids" "$1" || fail "cannot write the grids $1"
}

feature() {
    local name=$1 props=$2 x0=$3 y0=$4 x1=$5 y1=$6
    printf '{"type": "Feature", "properties": {"name": "%s"%s}, "geometry": {"type": "Polygon", ' \
        "$name" "${props:+, $props}"
    printf '"coordinates": [[[%s, %s], [%s, %s], [%s, %s], [%s, %s], [%s, %s]]]}}' \
        "$x0" "$y0" "$x1" "$y0" "$x1" "$y1" "$x0" "$y1" "$x0" "$y0"
}

collection() {
    local file=$1 sep=""
    shift
    {
        printf '{"type": "FeatureCollection", "crs": {"type": "name", "properties": '
        printf '{"name": "urn:ogc:def:crs:EPSG::32632"}}, "features": [\n'
        for f in "$@"; do
            printf '%s%s' "$sep" "$f"
            sep=$',\n'
        done
        printf '\n]}\n'
    } >"$file"
}

write_case() {
    local file=$1
    shift
    {
        printf '[domain]\ndim = 3\ndx = 1\n\n[run]\nt_end = 54000\n\n[terrain]\ndem = dem.tif\n\n'
        printf '[damage]\n'
        for kv in "$@"; do printf '%s\n' "$kv"; done
    } >"$file"
}

run_damage() {
    (cd "$T" && "$BIN" "$@" >"$T/out" 2>&1)
    rc=$?
}

plain_csv() {
    local file=$1 header=$2 bad
    checks=$((checks + 1))
    [ "$(head -1 "$file")" = "$header" ] ||
        fail "$(basename "$file"): the first line is not the header '$header': $(head -1 "$file")"
    printf '%s\n' "$header" | tr ',' '\n' | grep -qv '^[a-z][a-z0-9_]*$' &&
        fail "$(basename "$file"): a column name is not lower-case words: $header"
    bad=$(awk -F, 'NR == 1 { n = NF } NF != n { print NR ": " NF " fields, the header " n; exit }' "$file")
    [ -z "$bad" ] || fail "$(basename "$file"): line $bad"
}

stored_qml() {
    ogrinfo -ro -q -sql "SELECT styleQML FROM layer_styles WHERE f_table_name = '$2'" "$1" |
        sed -n '/<!DOCTYPE/,/<\/qgis>/p' | sed 's/^  styleQML (String) = //'
}

# expect_in FILE TEXT...: each TEXT appears in FILE
expect_in() {
    local file=$1
    shift
    for want in "$@"; do
        grep -qF -- "$want" "$file" || fail "$(basename "$file") lacks '$want': $(head -c 2000 "$file")"
    done
}
