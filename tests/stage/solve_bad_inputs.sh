#!/bin/bash
# Black-box test of spate-solve on bad inputs. Run from the repository root:
#   tests/stage/solve_bad_inputs.sh
# Every bad input must exit non-zero (1 for an input error, 2 for bad usage), print a clear error
# naming the offending file / option (and both kinds for a file of the wrong kind), and, since
# all of these fail before the run starts, leave an existing run directory byte-identical (every
# snapshot, the index, the checkpoint, the summary; no file added or removed).
# Exits 0 only if every check passes; prints each failed check.
set -u

source "$(dirname "$0")/../lib.bash"
need_bin SOLVE "${SPATE_SOLVE:-$ROOT/bin/spate-solve}"
need_bin PART "${SPATE_PARTICLES:-$ROOT/bin/spate-particles}"

write_good() {
    cat >"$1" <<'INI'
; solve_bad_inputs (tests/stage/solve_bad_inputs.sh): a tiny 2D dam break, 0.05 s
[domain]
dim = 2
dx = 0.1

[run]
t_end = 0.05
output_interval = 0.01

[wall:tank]
box = 0 0 4 2

[block:column]
box = 0 0 1 1
INI
}

# a good run to protect
write_good "$T/good.ini"
(cd "$T" && "$PART" --quiet good.ini) || { echo "FAIL: spate-particles on the good case"; exit 1; }
(cd "$T" && "$SOLVE" --quiet good.ini >"$T/out" 2>&1)
rc=$?
checks=$((checks + 1))
[ $rc -eq 0 ] || { echo "FAIL: good case exited $rc: $(cat "$T/out")"; exit 1; }
nsnap=$(ls "$T"/run/snap_*.h5 | wc -l)
[ "$nsnap" -ge 2 ] || fail "good case wrote $nsnap snapshots"
[ -s "$T/run/checkpoint.h5" ] && [ -s "$T/run/particles.xdmf" ] && [ -s "$T/run/summary.txt" ] ||
    fail "good case did not write checkpoint.h5, particles.xdmf and summary.txt"
cp -a "$T/run" "$T/run.ref"

run_unchanged() {
    diff -r "$T/run" "$T/run.ref" >/dev/null 2>&1 || fail "$1: run/ changed: $(diff -rq "$T/run" "$T/run.ref" 2>&1 | head -3)"
}

# bad NAME RC EXPECT... -- ARGS...: runs spate-solve ARGS in $T; it must exit RC and every EXPECT
# must appear in its output; run/ must be unchanged.
bad() {
    local name=$1 want_rc=$2
    shift 2
    local expect=()
    while [ "$1" != "--" ]; do
        expect+=("$1")
        shift
    done
    shift
    checks=$((checks + 1))
    (cd "$T" && "$SOLVE" "$@" >"$T/out" 2>&1)
    local rc=$?
    echo "$name: exit $rc: $(head -1 "$T/out")"
    [ $rc -ne 0 ] || fail "$name: exited 0"
    [ $rc -eq "$want_rc" ] || fail "$name: exited $rc, expected $want_rc"
    grep -q "error" "$T/out" || fail "$name: no error message: $(cat "$T/out")"
    for w in "${expect[@]}"; do
        grep -qF -- "$w" "$T/out" || fail "$name: message lacks '$w': $(cat "$T/out")"
    done
    run_unchanged "$name"
}

bad "missing particles file" 1 "nosuch.h5" "cannot open" -- --quiet --particles nosuch.h5 good.ini
bad "missing boundary file" 1 "nosuch_b.h5" "cannot open" -- --quiet --boundary nosuch_b.h5 good.ini
bad "boundary.h5 as --particles" 1 "boundary.h5" "'particles'" "'boundary'" -- \
    --quiet --particles boundary.h5 good.ini
bad "particles.h5 as --boundary" 1 "particles.h5" "'particles'" "'boundary'" -- \
    --quiet --boundary particles.h5 good.ini
printf 'not an hdf5 file\n' >"$T/garbage.h5"
bad "non-HDF5 particles file" 1 "garbage.h5" -- --quiet --particles garbage.h5 good.ini

write_good "$T/malformed.ini"
sed -i 's/^dx = 0.1$/dx 0.1/' "$T/malformed.ini"
bad "malformed case" 1 "malformed.ini:4:" "malformed line" -- --quiet malformed.ini
write_good "$T/unknown.ini"
sed -i 's/^t_end = 0.05$/t_end = 0.05\nt_stop = 1/' "$T/unknown.ini"
bad "unknown key" 1 "unknown.ini:" "unknown key 't_stop' in [run]" -- --quiet unknown.ini
write_good "$T/range.ini"
sed -i 's/^t_end = 0.05$/t_end = -1/' "$T/range.ini"
bad "out-of-range value" 1 "range.ini:" "t_end" -- --quiet range.ini
bad "missing case file" 1 "nosuch.ini" -- --quiet nosuch.ini

bad "--threads 0" 2 "--threads" "'0'" -- --quiet --threads 0 good.ini
bad "--threads abc" 2 "--threads" "'abc'" -- --quiet --threads abc good.ini
bad "--threads -3" 2 "--threads" "'-3'" -- --quiet --threads -3 good.ini
bad "--threads 2x" 2 "--threads" "'2x'" -- --quiet --threads 2x good.ini
bad "--max-steps 0" 2 "--max-steps" -- --quiet --max-steps 0 good.ini
bad "unknown option" 2 "no-such-option" "usage:" -- --quiet --no-such-option good.ini
bad "no case file" 2 "usage:" -- --quiet

# --restart without a checkpoint: fails before writing; the other run dir is untouched
mkdir -p "$T/empty_run"
bad "--restart without checkpoint" 1 "empty_run/checkpoint.h5" -- --quiet --restart --run empty_run good.ini
[ -z "$(ls -A "$T/empty_run")" ] || fail "--restart without checkpoint wrote into empty_run/: $(ls "$T/empty_run")"

# particles of another case (a different particle count) against a checkpoint: restart refuses
write_good "$T/other.ini"
sed -i 's/^box = 0 0 1 1$/box = 0 0 1 1.5/' "$T/other.ini"
mkdir -p "$T/other"
cp "$T/other.ini" "$T/other/case.ini"
(cd "$T/other" && "$PART" --quiet case.ini) || fail "spate-particles on other.ini"
bad "--restart with a checkpoint of another case" 1 "checkpoint" -- --quiet --restart \
    --particles other/particles.h5 --boundary other/boundary.h5 other.ini

finish solve_bad_inputs
