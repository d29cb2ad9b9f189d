#!/bin/bash
# Black-box test of the study report's command line and bad inputs (tools/report/report.py),
# run from the repository root: tests/stage/report_bad_inputs.sh (KEEP=1 keeps the folder).
# Pass: --help exits 0 naming every option, a bad option exits 2; each bad input exits 1 with one
# line naming the file (and the line and column where there is one) and the cause; a failed
# run leaves the previous report byte for byte and no tmp folder.
set -u
source "$(dirname "$0")/../lib.bash"
source "$ROOT/tests/stage/report_common.bash"
cd "$T" || exit 1

checks=$((checks + 1))
run_report --help
[ $rc -eq 0 ] || fail "--help exited $rc"
for opt in --case --run --maps --points --damage --include --outdir --name --quiet; do
    grep -q -- "$opt" "$T/out" || fail "--help does not name $opt"
done
checks=$((checks + 1))
run_report --bogus
[ $rc -eq 2 ] || fail "--bogus exited $rc (want 2)"

# expect_error WHAT TEXT ARGS...: the report exits 1 with one line holding TEXT, leaves no tmp
# folder, and leaves report/ as it was (compared with the copy in good/)
expect_error() {
    local what=$1 text=$2
    shift 2
    checks=$((checks + 1))
    run_report "$@"
    [ $rc -eq 1 ] || fail "$what: exit $rc (want 1): $(cat "$T/out")"
    grep -qF -- "$text" "$T/out" || fail "$what: message '$(cat "$T/out")' lacks '$text'"
    [ "$(wc -l <"$T/out")" -eq 1 ] || fail "$what: more than one line: $(cat "$T/out")"
    [ ! -e report.tmp ] || fail "$what: report.tmp left behind"
    if [ -e good ]; then
        diff -r report good >/dev/null 2>&1 || fail "$what: the previous report changed"
    fi
}

mkdir -p run
printf '[domain]\ndim = 3\ndx = 2\n[run]\nt_end = 5\n' >case.ini
expect_error "no summary" "spate-report: error: run/summary.txt: cannot read (No such file or directory): run the solver first"
checks=$((checks + 1))
[ ! -e report ] || fail "no summary: a report folder was made"

printf 'steps = 10\nparticles = 100\nt = 5\n' >run/summary.txt
run_report && [ $rc -eq 0 ] || fail "good study exited $rc: $(cat "$T/out")"
cp -r report good

printf 'the run went wrong\n' >run/summary.txt
expect_error "summary without keys" "run/summary.txt: no 'key = value' line: not a solver summary"
printf 'steps = 10\nparticles = 100\nt = 5\nwall_s = fast\n' >run/summary.txt
expect_error "a word as the wall time" "run/summary.txt: wall_s = 'fast' is not a number"
printf 'steps = 10\nparticles = 100\nt = 5\n' >run/summary.txt

expect_error "no case file" "nocase.ini: cannot read (No such file or directory)" --case nocase.ini
printf '[domain\ndim = 3\n' >bad.ini
expect_error "bad case file" "bad.ini: not a case file" --case bad.ini

printf 't,x200_Q_m3s\n0,1\n' >run/sections.csv
expect_error "sections without time_s" "run/sections.csv: no column 'time_s' in the header (t,x200_Q_m3s)"
printf 'time_s,x200_Q_m3s\n0,1\n1,fast\n' >run/sections.csv
expect_error "a word in sections.csv" "run/sections.csv: line 3: column 'x200_Q_m3s': 'fast' is not a number"
printf '# only a comment\n' >run/sections.csv
expect_error "sections.csv without a header" "run/sections.csv: no header line"
rm run/sections.csv

printf 'time_s,id,x,y,level_m,depth_m\n0,G1,1,2,3,0\n0,G2,1,2,3\n' >run/monitors.csv
expect_error "a short row in monitors.csv" "run/monitors.csv: line 3: 5 fields, the header has 6"
printf 'time_s,id,x,y,level_m\n0,G1,1,2,3\n' >run/monitors.csv
expect_error "monitors.csv without depth_m" "run/monitors.csv: no column 'depth_m'"
rm run/monitors.csv

printf 'x,y\n1,2\n' >points.csv
expect_error "points.csv without id" "points.csv: no column 'id'" --points points.csv

mkdir -p damage
printf '# Flood damage\n' >damage/summary.md
printf 'time_s,id,Y_m\nsoon,S1,1\n' >damage/substations.csv
expect_error "a word as a damage CSV's time" "damage/substations.csv: line 2: column 'time_s': 'soon' is not a number" --damage damage
printf 'time_s,id,Y_m\n0,S1,deep\n' >damage/substations.csv
expect_error "a word in a damage CSV" "damage/substations.csv: line 2: column 'Y_m': 'deep' is not a number" --damage damage
finish report_bad_inputs
