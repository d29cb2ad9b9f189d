#!/bin/bash
# `make -n` and `make -q` in a lab study (tests/stage/make_common.bash: a scratch copy of the
# spate tree and a study pointing at it) say the truth and change nothing: no file of the study
# or of the copy's bin/ and build/ changes (path, mtime, size, md5), and
# - up to date: -q exits 0, -n prints no command;
# - a new t_end: -n prints the solver's command and not the particles', -q exits 1, and
#   `make -n particles` / `make -q particles` find nothing to do; a real make then runs the
#   solver only;
# - a comment added to the case file: nothing to do;
# - a common/ source touched in the copy: -n prints its compile and both stages, -q exits 1;
#   a real make then compiles it and reruns both stages.
source "$(dirname "$0")/make_common.bash"

cd "$STUDY" || exit 1
make > "$T/make.log" 2>&1 || { echo "first make failed"; cat "$T/make.log"; exit 1; }

stage_cmds() { grep -E "^$S/bin/spate-[a-z]+ " "$T/out"; }
ran() { grep -c "^$S/bin/spate-$1 " "$T/out"; }
dry() { # dry WHAT WANT_Q WANT_STAGES [GOAL]: make -q exits WANT_Q, make -n lists WANT_STAGES
    local what=$1 want_q=$2 want=$3 goal=${4:-} before q got s f0=$fails
    before=$(snapshot)
    make -q $goal > "$T/out" 2>&1
    q=$?
    [ "$q" -eq "$want_q" ] || { fail "$what: make -q $goal exited $q (want $want_q)"; cat "$T/out"; }
    make -n $goal > "$T/out" 2>&1 || { fail "$what: make -n $goal failed"; cat "$T/out"; }
    got=
    for s in particles solve; do [ "$(ran $s)" -gt 0 ] && got="$got $s"; done
    got=${got# }
    [ "$got" = "$want" ] || { fail "$what: make -n $goal lists the stages '$got' (want '$want')"; cat "$T/out"; }
    [ -n "$want" ] || [ -z "$(grep -v "^make: Nothing to be done" "$T/out")" ] ||
        { fail "$what: make -n $goal printed commands"; cat "$T/out"; }
    [ "$(snapshot)" = "$before" ] || { fail "$what: make -q/-n $goal changed files:"
        diff <(echo "$before") <(snapshot) | head -10; }
    [ "$fails" -eq "$f0" ] && echo "ok   $what: make -q $goal exits $q, make -n $goal lists '$got'"
}
real_make() { # real_make WHAT WANT_STAGES: a real make runs WANT_STAGES
    local got s
    make > "$T/out" 2>&1 || { fail "$1: make failed"; cat "$T/out"; }
    got=
    for s in particles solve; do [ "$(ran $s)" -gt 0 ] && got="$got $s"; done
    [ "${got# }" = "$2" ] && echo "ok   $1: make runs '$2'" ||
        { fail "$1: make ran '${got# }' (want '$2')"; cat "$T/out"; }
}

dry "up to date" 0 ""
sed -i 's/t_end = 0.05/t_end = 0.075/' case.ini
dry "new t_end" 1 "solve"
dry "new t_end, goal particles" 0 "" particles
real_make "new t_end" "solve"
dry "after the solver's rerun" 0 ""
echo "; a comment" >> case.ini
dry "a comment" 0 ""
src=$(cd "$S" && ls -S common/*.c | tail -1)
(cd "$S" && touch "$src")
dry "touched $src" 1 "particles solve"
grep -q -- "-c $src" "$T/out" || { fail "make -n does not print the compile of $src"; cat "$T/out"; }
: > "$T/log"
real_make "touched $src" "particles solve"
[ "$(grep -c '^start cc .*\.o ' "$T/log")" -eq 1 ] || fail "make compiled $(grep -c '^start cc .*\.o ' "$T/log") objects (want 1)"
dry "after the rebuild" 0 ""
[ "$fails" -eq 0 ] && echo "make -n / -q ok"
exit "$fails"
