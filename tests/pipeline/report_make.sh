#!/bin/bash
# Pipeline test of `make report` (pipelines/rules.mk, tools/report/report.py) on the demo study
# (data/demo), coarser (dx 3 m) and shorter (t_end 20 s: the flood passes the section x200 from
# about 12 s and reaches the substation S-floor), with its gauges as POINTS, its substations and
# buildings as ASSETS and a page of notes as REPORT_INCLUDE. About 30 s on 2 busy cores.
# Pass: `make report` runs the chain and writes report/index.md with the run's facts, the four
# maps, the hydrograph of x200 whose peak is the CSV's, the gauges G1-G3, a plot per wet
# monitor point, every damage row of buildings.csv and substations_summary.csv, the notes;
# every plot is a real PNG and every link resolves. Then: a second `make report` and `make -q
# report` find nothing to do; a changed damage/summary.md, notes page or case comment remakes
# the report and no stage; `make clean` removes the report.
set -u
source "$(dirname "$0")/../lib.bash"
source "$ROOT/tests/stage/report_common.bash"
cd "$T" || exit 1
D=$ROOT/data/demo
sed -e 's/^dx = 2$/dx = 3/' -e 's/^t_end = 30$/t_end = 20/' -e "s|\.\./\.\./data/demo/|$D/|" \
    "$ROOT/pipelines/demo/case.ini" >case.ini
echo "Notes of the study: **checked by the report test**." >notes.md
cat >Makefile <<MK
SPATE   := $ROOT
DEM     := $D/valley.tif
VECTORS := \$(addprefix $D/,reservoir.geojson dam.geojson section.geojson gauges.geojson)
ASSETS  := \$(addprefix $D/,substations.geojson buildings.geojson)
POINTS  := $D/gauges.geojson
REPORT_INCLUDE := notes.md
include \$(SPATE)/pipelines/rules.mk
MK
checks=$((checks + 1))
grep -q '^dx = 3$' case.ini && grep -q '^t_end = 20$' case.ini || fail "the demo's case.ini changed: dx or t_end not set"

ran() { grep -c "$1" make.log; }
checks=$((checks + 1))
make report >make.log 2>&1 || { fail "make report failed: $(tail -20 make.log)"; finish report_make; }
for stage in spate-dem spate-solve spate-maxfields spate-damage spate-points report.py; do
    [ "$(ran "/$stage ")" -eq 1 ] || fail "first make report: $stage ran $(ran "/$stage ") times (want 1)"
done
R=report/index.md
particles=$(awk -F' = ' '$1 == "particles" { print $2 }' run/summary.txt)
expect_in $R "# spate study report: tmp." "| particles (at the end) | $particles |" "| particle spacing dx | 3 m |" \
    "| t_end (case file) | 20 s |" "The demo study (make demo)"
for map in max_depth max_speed arrival_time hazard_class; do
    expect_in $R "](../maxfields/$map.png)" "[\`$map.tif\`](../maxfields/$map.tif)"
done
read -r tp qp < <(column_peak run/sections.csv x200_Q_m3s)
expect_in $R "](hydrograph_x200.png)" "Peak $qp m³/s at t = $tp s"
for g in G1 G2 G3; do
    expect_in $R "| $g | "
done
# the monitor points the flood reached have a plot, the others are named dry
for g in $(awk -F, '!/^#/ && $1 != "id" && $7 + 0 > 0 { print $1 }' points.csv); do
    expect_in $R "](monitor_$g.png)"
    checks=$((checks + 1))
    png_ok report/monitor_$g.png
done
for csv in damage/buildings.csv damage/substations_summary.csv; do
    for id in $(awk -F, '!/^#/ && $1 != "id" { print $1 }' $csv); do
        expect_in $R "| $id | "
    done
done
expect_in $R "](damage_substations.png)" "### notes.md" "Notes of the study: **checked by the report test**."
checks=$((checks + 1))
png_ok report/hydrograph_x200.png
checks=$((checks + 1))
links_ok report

checks=$((checks + 1))
make report >make.log 2>&1
[ "$(ran 'bin/spate-[a-z]* \|report.py ')" -eq 0 ] || fail "second make report ran: $(grep 'bin/spate-[a-z]* \|report.py ' make.log)"
make -q report || fail "make -q report: exit $? after make report (want 0)"
# remade_alone WHAT: make report remakes the report and runs no stage
remade_alone() {
    checks=$((checks + 1))
    make report >make.log 2>&1 || fail "$1: make report failed: $(tail -5 make.log)"
    [ "$(ran 'report.py ')" -eq 1 ] || fail "$1: the report was not remade"
    [ "$(ran 'bin/spate-[a-z]* ')" -eq 0 ] || fail "$1: a stage ran: $(grep 'bin/spate-[a-z]* ' make.log)"
}
sleep 1
touch damage/summary.md
remade_alone "a new damage/summary.md"
echo "More notes." >>notes.md
remade_alone "a changed REPORT_INCLUDE page"
expect_in $R "More notes."
sed -i '1s/^; The demo study/; The demo study, shortened,/' case.ini
remade_alone "a new case comment"
expect_in $R "The demo study, shortened,"
checks=$((checks + 1))
make clean >make.log 2>&1
[ ! -e report ] || fail "make clean left report/"
finish report_make
