#!/bin/bash
# `make -j8` with common/ sources touched, in a scratch copy of the spate tree
# (tests/stage/make_common.bash) and in a lab study pointing at it. Pass:
# - in the study: one make of spate compiles each touched object once, writes the archive once
#   and links each stage binary once, no output is written by two processes at once, the two
#   compiles run side by side (the sub-make shares the study's jobserver), and both stages run;
# - at the top level of the copy: the same for the build (each object, the archive and the
#   eight stage binaries made once, compiles side by side);
# - back in the study: the relinked binaries rerun both stages without compiling anything,
#   and a second make then runs nothing (the forced spate sub-make does not make the stages
#   stale by itself); after a solver source is touched, only spate-solve is relinked and only
#   the solver reruns.
source "$(dirname "$0")/make_common.bash"

# the two smallest common sources
srcs=$(cd "$S" && ls -S common/*.c | tail -2)
nsrc=$(echo $srcs | wc -w)

count() { grep -c -- "$1" "$T/log"; } # count PATTERN: lines of the cc/ar log matching it
check_build() { # check_build WHAT NBINS: the log of one make, NBINS stage binaries linked
    local what=$1 nbins=$2 n out dup
    grep -q '^OVERLAP' "$T/log" && fail "$what: an output written by two processes at once: $(grep '^OVERLAP' "$T/log" | head -3)"
    dup=$(grep '^start' "$T/log" | awk '{ print $3 }' | sort | uniq -d)
    [ -z "$dup" ] && echo "ok   $what: no output made twice" || fail "$what: made more than once: $dup"
    for s in $srcs; do
        out=$S/build/${s%.c}.o
        n=$(grep -c "^start cc $out " "$T/log")
        [ "$n" -eq 1 ] || fail "$what: $s compiled $n times (want 1)"
    done
    n=$(count '^start cc .*\.o ')
    [ "$n" -eq "$nsrc" ] || fail "$what: $n objects compiled (want the $nsrc touched)"
    n=$(count '^start ar ')
    [ "$n" -eq 1 ] || fail "$what: the archive written $n times (want 1)"
    n=$(count "^start cc $S/bin/spate-")
    [ "$n" -eq "$nbins" ] || fail "$what: $n stage binaries linked (want $nbins)"
    n=$(grep '^start cc .*\.o ' "$T/log" | awk '$4 > m { m = $4 } END { print m + 0 }')
    [ "$n" -ge 2 ] && echo "ok   $what: compiles ran side by side" ||
        fail "$what: the compiles never ran side by side (no shared jobserver?)"
}
stages_ran() { grep -c "^$S/bin/spate-$1 " "$T/make.log"; }

# 1. in the study, after touching common sources
(cd "$S" && touch $srcs)
: > "$T/log"
if make -C "$STUDY" -j8 > "$T/make.log" 2>&1; then echo "ok   study make -j8"; else
    fail "study make -j8 failed"; tail -20 "$T/make.log"; fi
check_build "study make -j8" 2
[ "$(stages_ran particles)" -eq 1 ] && [ "$(stages_ran solve)" -eq 1 ] ||
    fail "study make -j8: particles ran $(stages_ran particles) times, solve $(stages_ran solve) (want 1 1)"
[ -f "$STUDY/run/summary.txt" ] || fail "study make -j8: no run/summary.txt"

# 2. the top level of the copy
sleep 1
(cd "$S" && touch $srcs)
: > "$T/log"
if make -C "$S" -j8 all > "$T/make.log" 2>&1; then echo "ok   top-level make -j8"; else
    fail "top-level make -j8 failed"; tail -20 "$T/make.log"; fi
check_build "top-level make -j8" "$(ls -d "$S"/stages/*/ | wc -l)"

# 3. the study again: new binaries rerun the stages, then nothing is left to do
: > "$T/log"
make -C "$STUDY" -j8 > "$T/make.log" 2>&1 || { fail "study make -j8 after the rebuild failed"; tail -20 "$T/make.log"; }
[ "$(count '^start')" -eq 0 ] || fail "the study's make rebuilt spate again: $(head -3 "$T/log")"
[ "$(stages_ran particles)" -eq 1 ] && [ "$(stages_ran solve)" -eq 1 ] ||
    fail "new binaries: particles ran $(stages_ran particles) times, solve $(stages_ran solve) (want 1 1)"
make -C "$STUDY" -j8 > "$T/make.log" 2>&1 || fail "third study make failed"
[ "$(stages_ran particles)" -eq 0 ] && [ "$(stages_ran solve)" -eq 0 ] ||
    fail "up to date: particles ran $(stages_ran particles) times, solve $(stages_ran solve) (want 0 0)"

# 4. a solver source touched: the study relinks spate-solve only and reruns the solver only
src=$(cd "$S" && ls -S stages/solve/*.c | tail -1)
(cd "$S" && touch "$src")
: > "$T/log"
make -C "$STUDY" -j8 > "$T/make.log" 2>&1 || { fail "study make -j8 after touching $src failed"; tail -20 "$T/make.log"; }
got="$(count '^start cc .*\.o ') $(count "^start cc $S/bin/spate-solve ") $(count '^start cc ')"
[ "$got" = "1 1 2" ] || fail "touched $src: objects, links of spate-solve, cc runs: $got (want 1 1 2)"
[ "$(stages_ran particles)" -eq 0 ] && [ "$(stages_ran solve)" -eq 1 ] ||
    fail "touched $src: particles ran $(stages_ran particles) times, solve $(stages_ran solve) (want 0 1)"
[ "$fails" -eq 0 ] && echo "make -j ok"
exit "$fails"
