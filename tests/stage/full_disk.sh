#!/bin/bash
# Black-box test of the stages on a full disk, simulated by a file-size limit (ulimit -f with
# SIGXFSZ ignored, so that a write past it fails with EFBIG as a full disk fails with ENOSPC):
# spate-particles and spate-solve must exit 1 (HDF5's exit handler once crashed, exit 139, or
# looped, on the file whose close had failed) with an error that names the file and the
# system's cause, leave no .tmp file, and leave the outputs already there unchanged.
# Run from the repository root: tests/stage/full_disk.sh
set -u
. "$(dirname "$0")/../lib.bash"
for b in particles solve; do need_bin _ "$ROOT/bin/spate-$b"; done
small_tank_case "$T/case.ini"
(cd "$T" && "$ROOT/bin/spate-particles" --quiet case.ini && "$ROOT/bin/spate-solve" --quiet case.ini) ||
    { echo "full_disk: the case does not run: fix that first"; exit 1; }
md5sum "$T/particles.h5" "$T/boundary.h5" "$T"/run/* >"$T/before.md5"

# limited KB STAGE ARGS...: the stage in $T with files limited to KB kilobytes
limited() {
    local kb=$1
    shift
    (cd "$T" && trap '' XFSZ && ulimit -f "$kb" && "$ROOT/bin/$@" >"$T/out" 2>&1)
    rc=$?
}

# refused WHAT FILE: the last limited run exited 1 naming FILE and the cause, nothing changed
refused() {
    checks=$((checks + 1))
    [ $rc -eq 1 ] || fail "$1: exit $rc, expected 1: $(head -c 400 "$T/out")"
    grep -qF "$2" "$T/out" || fail "$1: the error does not name $2: $(head -c 400 "$T/out")"
    grep -qF "File too large" "$T/out" || fail "$1: the error does not give the cause: $(head -c 400 "$T/out")"
    grep -q "infinite loop" "$T/out" && fail "$1: HDF5 looped closing the library"
    md5sum --quiet -c "$T/before.md5" >/dev/null 2>&1 || fail "$1: an existing output changed"
    [ -z "$(find "$T" -name '*.tmp')" ] || fail "$1: left $(find "$T" -name '*.tmp')"
}

limited 8 spate-particles case.ini
refused "spate-particles" "not written"
limited 8 spate-solve --restart case.ini
refused "spate-solve" "not written"

finish full_disk
