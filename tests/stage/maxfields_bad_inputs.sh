#!/bin/bash
# Black-box test of spate-maxfields on bad inputs: bad usage exits 2; a missing, non-HDF5 or
# wrong-kind grids file, a time outside the series, --times on a file without a series, an
# output folder that cannot be made and an output name taken by a folder each exit 1 with a
# message naming the file and cause, and leave the outputs of an earlier run byte-identical with
# no tmp files.
#   tests/stage/maxfields_bad_inputs.sh   (KEEP=1 keeps the scratch folder)
source "$(dirname "$0")/maxfields_common.bash"

"$MK" "$T/grids.h5" || { echo "maxfields_bad_inputs: helper failed"; exit 1; }
"$MK" "$T/noseries.h5" noseries || { echo "maxfields_bad_inputs: helper failed"; exit 1; }
O=$T/out

# --help
checks=$((checks + 1))
out=$("$BIN" --help 2>&1)
rc=$?
[ $rc -eq 0 ] || fail "--help exited $rc"
for opt in --grids --outdir --times --no-png --no-series --threshold --time-unit --quiet --help; do
    case $out in *"$opt"*) ;; *) fail "--help does not mention $opt" ;; esac
done

# bad usage exits 2 with a message
# usage EXPECT ARGS...
usage() {
    local want=$1
    shift
    checks=$((checks + 1))
    "$BIN" "$@" >"$T/out.txt" 2>&1
    local rc=$?
    [ $rc -eq 2 ] || fail "'$*': exit $rc, expected 2"
    grep -qF -- "$want" "$T/out.txt" || fail "'$*': message lacks '$want': $(cat "$T/out.txt")"
}
usage "unknown option '--bogus'" --bogus
usage "unexpected argument 'extra'" --grids "$T/grids.h5" extra
usage "option needs a value: '--times'" --times
usage "--times '10,x': item 2 'x': expected a time >= 0 in seconds" --times 10,x
usage "--times '-5': item 1 '-5'" --times -5
usage "--times '10,,20': item 2" --times 10,,20
usage "--threshold: expected a depth > 0 (m), got '0'" --threshold 0
usage "--time-unit: expected s, min or h, got 'days'" --time-unit days

# a good run, kept as the reference
checks=$((checks + 1))
"$BIN" --quiet --grids "$T/grids.h5" --outdir "$O" --times 20 >"$T/out.txt" 2>&1 ||
    { echo "FAIL: good run: $(cat "$T/out.txt")"; exit 1; }
cp -a "$O" "$T/ref"

# bad_run EXPECT... -- ARGS...: exit 1, every EXPECT in the message, $O unchanged, no tmp files
bad_run() {
    local wants=()
    while [ "$1" != "--" ]; do wants+=("$1"); shift; done
    shift
    checks=$((checks + 1))
    "$BIN" "$@" >"$T/out.txt" 2>&1
    local rc=$?
    [ $rc -eq 1 ] || fail "'$*': exit $rc, expected 1"
    grep -q "error" "$T/out.txt" || fail "'$*': no error message: $(cat "$T/out.txt")"
    for want in "${wants[@]}"; do
        grep -qF -- "$want" "$T/out.txt" || fail "'$*': message lacks '$want': $(cat "$T/out.txt")"
    done
    diff -r "$O" "$T/ref" >/dev/null || fail "'$*': outputs changed: $(diff -rq "$O" "$T/ref")"
    ls "$O"/*.tmp* >/dev/null 2>&1 && fail "'$*': tmp files left: $(ls "$O"/*.tmp*)"
}

bad_run "$T/missing.h5" "cannot open" -- --grids "$T/missing.h5" --outdir "$O"
echo "not hdf5" >"$T/text.h5"
bad_run "$T/text.h5" "not an HDF5 file" -- --grids "$T/text.h5" --outdir "$O"
bad_run "$T" "cannot open" -- --grids "$T" --outdir "$O"
# a GDAL raster is not a grids file
printf 'ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2\n3 4\n' >"$T/dem.asc"
bad_run "$T/dem.asc" "not an HDF5 file" -- --grids "$T/dem.asc" --outdir "$O"
bad_run "--times: 500 s is outside the series (3 times from 10 to 30 s)" -- \
    --grids "$T/grids.h5" --outdir "$O" --times 20,500
bad_run "$T/noseries.h5" "--times: the file has no time series" -- \
    --grids "$T/noseries.h5" --outdir "$O" --times 20
touch "$T/afile"
bad_run "$T/afile/sub" "cannot create the output folder" -- --grids "$T/grids.h5" --outdir "$T/afile/sub"
bad_run "$T/afile" "not a folder" -- --grids "$T/grids.h5" --outdir "$T/afile"

# a failure while writing (one output name taken by a folder: a quicklook, a NetCDF series, or a
# series that --no-series would remove) leaves every output as it was
# busy NAME [ARGS...]
busy() {
    local name=$1
    shift
    checks=$((checks + 1))
    rm -rf "$T/busy" "$T/busy.ref"
    mkdir -p "$T/busy"
    cp -a "$O"/. "$T/busy/"
    rm -f "$T/busy/$name"
    mkdir "$T/busy/$name"
    cp -a "$T/busy" "$T/busy.ref"
    "$BIN" --grids "$T/grids.h5" --outdir "$T/busy" --times 20 "$@" >"$T/out.txt" 2>&1
    local rc=$?
    [ $rc -eq 1 ] || fail "$name taken by a folder: exit $rc, expected 1"
    grep -qF "$name" "$T/out.txt" || fail "busy: message does not name $name: $(cat "$T/out.txt")"
    ls "$T/busy"/*.tmp* >/dev/null 2>&1 && fail "busy $name: tmp files left: $(ls "$T/busy"/*.tmp*)"
    diff -r "$T/busy" "$T/busy.ref" >/dev/null ||
        fail "busy $name: outputs changed: $(diff -rq "$T/busy" "$T/busy.ref")"
}
busy max_speed.png
busy series_q.nc
busy series_depth.nc --no-series

# a spate file of another kind (a particle file of a tiny lab case)
small_tank_case "$T/case.ini"
if [ -x ./bin/spate-particles ] && (cd "$T" && "$OLDPWD/bin/spate-particles" --quiet case.ini >/dev/null 2>&1); then
    bad_run "$T/particles.h5" "expected a 'grids' file" "found kind 'particles'" -- \
        --grids "$T/particles.h5" --outdir "$O"
fi

finish maxfields_bad_inputs
