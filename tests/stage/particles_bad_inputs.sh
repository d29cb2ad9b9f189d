#!/bin/bash
# Black-box test of spate-particles on good and bad inputs. Run from the repository root:
#   tests/stage/particles_bad_inputs.sh
# Every bad input must exit non-zero, print an error naming the case file (and line/key where
# there is one), and leave existing particles.h5/boundary.h5 byte-identical.
# Exits 0 only if every check passes; prints each failed check.
set -u

source "$(dirname "$0")/../lib.bash"
need_bin BIN "${SPATE_PARTICLES:-./bin/spate-particles}"

write_good() {
    cat >"$1" <<'EOF'
; 2D dam break, small
[domain]
dim = 2
dx = 0.1

[fluid]
c0 = auto

[run]
t_end = 1

[wall:tank]
box = 0 0 4 2

[block:column]
box = 0 0 1 1
EOF
}

# --help
checks=$((checks + 1))
out=$("$BIN" --help 2>&1)
rc=$?
[ $rc -eq 0 ] || fail "--help exited $rc"
for opt in --particles --boundary --quiet --help; do
    case $out in *"$opt"*) ;; *) fail "--help does not mention $opt" ;; esac
done

# bad usage exits 2
checks=$((checks + 1))
"$BIN" >/dev/null 2>&1
rc=$?
[ $rc -eq 2 ] || fail "no case file: exit $rc, expected 2"
"$BIN" --no-such-option x.ini >/dev/null 2>&1
rc=$?
[ $rc -eq 2 ] || fail "unknown option: exit $rc, expected 2"

# a good case writes both files
checks=$((checks + 1))
write_good "$T/good.ini"
(cd "$T" && "$BIN" good.ini >"$T/out" 2>&1)
rc=$?
[ $rc -eq 0 ] || fail "good case exited $rc: $(cat "$T/out")"
[ -s "$T/particles.h5" ] || fail "good case did not write particles.h5"
[ -s "$T/boundary.h5" ] || fail "good case did not write boundary.h5"
grep -q "100 particles" "$T/out" || fail "summary does not say '100 particles': $(cat "$T/out")"
ls "$T"/*.tmp >/dev/null 2>&1 && fail "good case left tmp files: $(ls "$T"/*.tmp)"
if command -v h5dump >/dev/null 2>&1; then
    h5dump -a /spate_kind "$T/particles.h5" 2>/dev/null | grep -q '"particles"' ||
        fail "particles.h5 has no spate_kind \"particles\""
    h5dump -a /spate_kind "$T/boundary.h5" 2>/dev/null | grep -q '"boundary"' ||
        fail "boundary.h5 has no spate_kind \"boundary\""
fi
# --quiet prints nothing on success; --particles/--boundary pick the names
(cd "$T" && "$BIN" --quiet --particles p2.h5 --boundary b2.h5 good.ini >"$T/out" 2>&1)
rc=$?
[ $rc -eq 0 ] || fail "--quiet run exited $rc"
[ -s "$T/out" ] && fail "--quiet printed: $(cat "$T/out")"
[ -s "$T/p2.h5" ] && [ -s "$T/b2.h5" ] || fail "--particles/--boundary files not written"

cp "$T/particles.h5" "$T/particles.ref"
cp "$T/boundary.h5" "$T/boundary.ref"

# bad_case NAME EXPECT...: runs the stage in $T on case file NAME; every EXPECT must appear in
# the error output
bad_case() {
    local name=$1
    shift
    checks=$((checks + 1))
    (cd "$T" && "$BIN" "$name" >"$T/out" 2>&1)
    local rc=$?
    [ $rc -ne 0 ] || fail "$name: exited 0"
    [ $rc -eq 1 ] || fail "$name: exited $rc, expected 1"
    grep -q "error" "$T/out" || fail "$name: no error message: $(cat "$T/out")"
    for want in "$@"; do
        grep -qF -- "$want" "$T/out" || fail "$name: message lacks '$want': $(cat "$T/out")"
    done
    cmp -s "$T/particles.h5" "$T/particles.ref" || fail "$name: particles.h5 changed"
    cmp -s "$T/boundary.h5" "$T/boundary.ref" || fail "$name: boundary.h5 changed"
    ls "$T"/*.tmp >/dev/null 2>&1 && fail "$name: left tmp files: $(ls "$T"/*.tmp)"
}

# malformed line
write_good "$T/malformed.ini"
sed -i 's/^dx = 0.1$/dx 0.1/' "$T/malformed.ini"
bad_case malformed.ini "malformed.ini:4:" "malformed line"

# unknown key
write_good "$T/unknown.ini"
sed -i 's/^c0 = auto$/c00 = auto/' "$T/unknown.ini"
bad_case unknown.ini "unknown.ini:7:" "unknown key 'c00' in [fluid]"

# out of range
write_good "$T/range.ini"
sed -i 's/^dx = 0.1$/dx = -0.1/' "$T/range.ini"
bad_case range.ini "range.ini:4:" "[domain] dx: must be > 0, got -0.1"

# missing case file
bad_case missing.ini "missing.ini" "cannot open"

# block outside the tank
write_good "$T/outside.ini"
sed -i 's/^box = 0 0 1 1$/box = 3.5 0 4.5 1/' "$T/outside.ini"
bad_case outside.ini "outside.ini:15:" "[block:column]" "outside the tank"

# a wall through the block
write_good "$T/through.ini"
printf '\n[wall:baffle]\npolyline = 0.5 0.2 0.5 3\n' >>"$T/through.ini"
bad_case through.ini "through.ini:15:" "[wall:baffle]" "cuts through"

# a NUL byte inside a value: inih would end the line there and drop the rest unseen
write_good "$T/nul.ini"
sed -i 's/^dx = 0.1$/dx = 0.1\x00abc/' "$T/nul.ini"
bad_case nul.ini "nul.ini:4:" "a NUL byte at column 9"

# rho0 = 1e308: every density and pressure the case makes is inf (written silently before)
write_good "$T/huge.ini"
sed -i 's/^c0 = auto$/c0 = auto\nrho0 = 1e308/' "$T/huge.ini"
bad_case huge.ini "huge.ini: the particles it makes" "/particles/rho" "must be positive and finite"

# the same wall twice (its faces would count twice; it was kept and moved the front)
write_good "$T/twice.ini"
printf '\n[wall:b1]\npolyline = 3 0 3 0.5\n\n[wall:b2]\npolyline = 3 0 3 0.5\n' >>"$T/twice.ini"
bad_case twice.ini "twice.ini:21:" "[wall:b2] repeats [wall:b1] (line 18)"

# a dx far too fine for the machine (1.1e9 particles, about 356 GB for the solver) and for the
# ids (4e10): refused up front, within seconds, not after allocating (dx = 1e-4 once took 12 GB)
write_good "$T/fine.ini"
sed -i 's/^dx = 0.1$/dx = 3e-5/' "$T/fine.ini"
bad_case fine.ini "fine.ini" "the blocks make about 1.11e+09 particles" "more than this machine's"
write_good "$T/finer.ini"
sed -i 's/^dx = 0.1$/dx = 5e-6/' "$T/finer.ini"
bad_case finer.ini "finer.ini" "4e+10 particles" "more than the particle ids can number"

# unwritable output: nothing changes
checks=$((checks + 1))
(cd "$T" && "$BIN" --boundary nodir/boundary.h5 good.ini >"$T/out" 2>&1)
rc=$?
[ $rc -eq 1 ] || fail "unwritable boundary: exit $rc, expected 1"
cmp -s "$T/particles.h5" "$T/particles.ref" || fail "unwritable boundary: particles.h5 changed"
ls "$T"/*.tmp >/dev/null 2>&1 && fail "unwritable boundary: left tmp files"

finish particles_bad_inputs
