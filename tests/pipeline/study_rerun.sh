#!/bin/bash
# Pipeline test: a study folder driven by pipelines/rules.mk runs every stage once, a second
# `make` runs nothing, a changed [run] section reruns the solver only, a changed water block
# reruns both stages, `make -B solve` reruns both (without rebuilding spate), and a run
# interrupted before its summary is rerun.
set -u
source "$(dirname "$0")/../lib.bash"
cd "$T" || exit 1
printf 'SPATE := %s\ninclude $(SPATE)/pipelines/rules.mk\n' "$ROOT" > Makefile
small_tank_case case.ini
fail=0
ran() { grep -c "bin/spate-$1 " make.log; }
check() { # check WHAT EXPECTED_PARTICLES EXPECTED_SOLVE
    local p s
    p=$(ran particles)
    s=$(ran solve)
    if [ "$p" != "$2" ] || [ "$s" != "$3" ]; then
        echo "FAIL $1: spate-particles ran $p times (want $2), spate-solve $s (want $3)"
        cat make.log
        fail=1
    else
        echo "ok   $1"
    fi
}
make > make.log 2>&1 || { echo "first make failed"; cat make.log; exit 1; }
check "first make runs both stages" 1 1
[ -f run/summary.txt ] && [ -f run/particles.xdmf ] || { echo "FAIL: no run/summary.txt or xdmf"; fail=1; }
make > make.log 2>&1
check "second make runs nothing" 0 0
sleep 1
sed -i 's/t_end = 0.05/t_end = 0.075/' case.ini
make > make.log 2>&1
check "changed [run] t_end reruns the solver only" 0 1
sed -i 's/box = 0 0 1 1/box = 0 0 0.8 1/' case.ini
make > make.log 2>&1
check "changed [block:water] reruns both" 1 1
echo "; a comment" >> case.ini
make > make.log 2>&1
check "a comment reruns nothing (stages see their sections without comments)" 0 0
make -B solve > make.log 2>&1
check "make -B solve reruns both (the rule of -B remakes every prerequisite)" 1 1
if grep -q -- "-c common/\|ar rcs" make.log; then
    echo "FAIL make -B in a study rebuilt spate itself"
    fail=1
fi
rm run/summary.txt
make > make.log 2>&1
check "a run without its summary is rerun" 0 1
make particles > make.log 2>&1
check "make particles with nothing stale" 0 0
exit $fail
