#!/bin/bash
# Black-box test of the study report (tools/report/report.py) on a study folder made here, run
# from the repository root: tests/stage/report_parts.sh (KEEP=1 keeps the folder).
# The full study: a run with an inlet's volume balance, two sections (x200: Q 0 -> 640 m3/s at
# 6 s, its volume to 2600 m3; left_bank: always 0), three monitor points (G1, G2 wet, G3 dry),
# points.csv with its comment line, two maps (max_depth and an unnamed one), damage in the
# format without a comment line and with units in the column names (damage_eur), a per-time
# substation CSV, and gauges.md included.
# Pass: the page holds the run's facts, every map, section, wet point, gauge row and damage row,
# the captions give each curve's peak as the CSV has it, every PNG is a 700 x 320 plot whose
# curve spans the plot's height (a flat one does not), every link resolves, no tmp folder is
# left; a study with only summary.txt and its case gets a page whose every other part says why
# it is missing, as does a --damage or --points that names no file; --name sets the title, and
# two points whose names give the same file name get a plot each.
set -u
source "$(dirname "$0")/../lib.bash"
source "$ROOT/tests/stage/report_common.bash"
cd "$T" || exit 1

# ---- the full study --------------------------------------------------------------------------
mkdir -p full/run full/maxfields full/damage
cd full || exit 1
cat >case.ini <<'CASE'
; A test study for the report: a reservoir
; behind a dam, released at t = 0.
[domain]
dim = 3
dx = 2.5   ; m
[run]
t_end = 12
CASE
cat >run/summary.txt <<'SUM'
steps = 1234
particles = 5678
t = 12
wall_s = 185.5
threads = 2
outflow_particles = 7
outflow_volume_m3 = 12.5
volume_initial_m3 = 20000
volume_entered_m3 = 300
volume_left_m3 = 12.5
volume_domain_m3 = 20287.5
volume_balance_m3 = 1.5e-09
below_terrain_max = 0
below_terrain_snapshots = 0
SUM
{
    echo "time_s,x200_Q_m3s,x200_volume_m3,left_bank_Q_m3s,left_bank_volume_m3"
    for t in 0 1 2 3 4 5 6 7 8 9 10 11 12; do
        q=$(awk -v t=$t 'BEGIN { q = t < 2 ? 0 : (t <= 6 ? (t - 2) * 160 : 640 - (t - 6) * 40); print q }')
        v=$(awk -v t=$t 'BEGIN { print t * 200 + 200 }')
        echo "$t,$q,$v,0,0"
    done
} >run/sections.csv
{
    echo "time_s,id,x,y,level_m,depth_m,vx,vy,vz,p_pa"
    for t in 0 1 2 3 4 5 6 7 8; do
        d1=$(awk -v t=$t 'BEGIN { print t < 1 ? 0 : t * 0.5 }')
        d2=$(awk -v t=$t 'BEGIN { print t < 3 ? 0 : (t - 3) * 0.25 }')
        echo "$t,G1,352130.000,5085080.000,100,$d1,1.5,0,0,0"
        echo "$t,G2,352200.000,5085080.000,90,$d2,0,2,0,0"
        echo "$t,G3,352280.000,5085080.000,,0,,,,"
    done
} >run/monitors.csv
cat >points.csv <<'CSV'
# spate-points: 9 monitor samples every 1 s (run/monitors.h5); arrival = when the depth reaches 0.1 m
id,x,y,terrain_z_m,arrival_s,max_level_m,max_depth_m,time_of_max_depth_s
G1,352130.000,5085080.000,96.000,1.200,100.000,4.000,8.000
G2,352200.000,5085080.000,88.750,3.400,90.000,1.250,8.000
G3,352280.000,5085080.000,85.000,,,0.000,
CSV
cat >gauges.md <<'MD'
| gauge | max level spate (m) | reference (m) |
|---|---|---|
| G1 | 100.0 | 99.5 |
MD
printf 'ncols 4\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n0 50 100 150\n200 250 255 10\n' >m.asc
gdal_translate -q -of PNG -ot Byte m.asc maxfields/max_depth.png &&
    gdal_translate -q -of GTiff m.asc maxfields/max_depth.tif &&
    gdal_translate -q -of PNG -ot Byte m.asc maxfields/depth_t60.png || fail "cannot make the maps"
cat >damage/summary.md <<'MD'
# Flood damage: case.ini

## Buildings and land use

2 polygons, 1 flooded; damage **4200 EUR 2010**.
MD
cat >damage/buildings.csv <<'CSV'
id,class,area_m2,depth_mean_m,damage_eur
house-floor,residential,100.00,1.2500,4200.00
"shed, old",residential,20.00,0.0000,0.00
CSV
{
    echo "# spate-damage: a comment line, as before"
    echo "time_s,id,type,Y_m,damage_eur"
    for t in 0 1 2 3 4; do
        echo "$t,S-floor,HV,$(awk -v t=$t 'BEGIN { print t * 0.4 }'),$((t * 10))"
        echo "$t,S-side,LV,0,0"
    done
} >damage/substations.csv

checks=$((checks + 1))
run_report --maps maxfields --points points.csv --damage damage --include gauges.md
[ $rc -eq 0 ] || fail "full study exited $rc: $(cat "$T/out")"
expect_in "$T/out" "figures" "report/index.md"
R=report/index.md
[ -f $R ] || { fail "no $R"; 
# names: --name is the title; two points whose names make the same file name get two files
mkdir -p run && printf 'time_s,id,depth_m\n0,G 4,0\n0,G_4,0\n1,G 4,1\n1,G_4,2\n' >run/monitors.csv
run_report --name "Valley/test 2"
checks=$((checks + 1))
[ $rc -eq 0 ] || fail "names: exited $rc: $(cat "$T/out")"
expect_in report/index.md "# spate study report: Valley/test 2" "](monitor_G_4.png)" "](monitor_G_4_2.png)" \
    "Monitor point G 4: water depth" "Monitor point G_4: water depth"
checks=$((checks + 1))
links_ok report
finish report_parts; }
[ ! -e report.tmp ] || fail "report.tmp left behind"
expect_in $R "# spate study report: full" "A test study for the report: a reservoir behind a dam, released at t = 0." \
    "| particles (at the end) | 5678 |" "| particle spacing dx | 2.5 m |" "| t_end (case file) | 12 s |" \
    "| steps | 1234 |" "185.5 s (3.1 min) on 2 threads" "7 particles, 12.5 m³" \
    "| volume balance (initial + entered - left - domain) | 1.5e-09 m³ |" \
    "| volume entered | 300 m³ |"
# the maps: max_depth first with its caption and GeoTIFF, then the unnamed one
expect_in $R "](../maxfields/max_depth.png)" "Maximum water depth over the run (m)" \
    "[\`max_depth.tif\`](../maxfields/max_depth.tif)" "](../maxfields/depth_t60.png)" "The quicklook depth_t60.png"
checks=$((checks + 1))
[ "$(grep -n '](../maxfields/max_depth.png)' $R | head -1 | cut -d: -f1)" -lt \
  "$(grep -n '](../maxfields/depth_t60.png)' $R | head -1 | cut -d: -f1)" ] ||
    fail "max_depth is not the first map"
# a hydrograph per section, its peak and volume as the CSV has them
read -r tp qp < <(column_peak run/sections.csv x200_Q_m3s)
[ "$tp $qp" = "6 640" ] || fail "column_peak of x200: '$tp $qp' (want '6 640')"
expect_in $R "![Figure 3](hydrograph_x200.png)" "Hydrograph of section x200" \
    "Peak $qp m³/s at t = $tp s; 2600 m³ through it by t = 12 s." \
    "![Figure 4](hydrograph_left_bank.png)" "Hydrograph of section left_bank" "Peak 0 m³/s"
# the gauge table: every point of points.csv, its comment, then gauges.md
expect_in $R "| id | x | y | terrain_z_m | arrival_s | max_level_m | max_depth_m | time_of_max_depth_s |" \
    "| G1 | 352130.000 | 5085080.000 | 96.000 | 1.200 | 100.000 | 4.000 | 8.000 |" \
    "| G2 | 352200.000 |" "| G3 | 352280.000 | 5085080.000 | 85.000 | – | – | 0.000 | – |" \
    "> spate-points: 9 monitor samples every 1 s" "### gauges.md" "| G1 | 100.0 | 99.5 |"
# the monitor points: the overview of the two wet ones, one figure each, G3 named dry
read -r tm dm < <(column_peak <(grep -e '^time_s' -e ',G1,' run/monitors.csv) depth_m)
expect_in $R "](monitors_depth.png)" "at the 2 monitor points the flood reached" \
    "](monitor_G1.png)" "Maximum depth $dm m at t = $tm s; arrival (dotted line) at 1.2 s." \
    "](monitor_G2.png)" "Maximum depth 1.25 m at t = 8 s; arrival (dotted line) at 3.4 s." \
    "Dry at every sample (depth 0, not plotted): G3."
checks=$((checks + 1))
[ ! -e report/monitor_G3.png ] || fail "the dry point G3 has a plot"
# the damage: summary.md nested under the report's headings, every row of the per-asset CSV
# by its header (no comment line), the per-time CSV (after its comment line) as a plot
expect_in $R "## Damage" "### Flood damage: case.ini" "#### Buildings and land use" "damage **4200 EUR 2010**" \
    "| id | class | area_m2 | depth_mean_m | damage_eur |" \
    "| house-floor | residential | 100.00 | 1.2500 | 4200.00 |" "| shed, old | residential | 20.00 | 0.0000 | 0.00 |" \
    "](damage_substations.png)" "(Y_m: the area-weighted mean depth over its grid cells, m)"
checks=$((checks + 1))
[ "$(grep -c '^# ' $R)" -eq 1 ] || fail "more than one level-1 heading: $(grep '^# ' $R)"
# every figure a real plot; the rising curves span most of the plot's height, the flat one not
for png in hydrograph_x200 hydrograph_left_bank monitors_depth monitor_G1 monitor_G2 damage_substations; do
    checks=$((checks + 1))
    png_ok report/$png.png
done
for png in hydrograph_x200 monitor_G1; do
    checks=$((checks + 1))
    s=$(curve_span report/$png.png)
    awk -v s="$s" 'BEGIN { exit !(s > 0.45) }' || fail "$png.png: the curve spans $s of the height"
done
checks=$((checks + 1))
s=$(curve_span report/hydrograph_left_bank.png)
awk -v s="$s" 'BEGIN { exit !(s < 0.05) }' || fail "hydrograph_left_bank.png (Q = 0): the curve spans $s"
checks=$((checks + 1))
links_ok report
expect_in $R "## Inputs" "- [\`run/summary.txt\`](../run/summary.txt)" "- [\`damage/buildings.csv\`](../damage/buildings.csv)" \
    "- [\`gauges.md\`](../gauges.md)"

# a rerun replaces the folder: a file of the old report does not stay
touch report/stale.png
run_report --maps maxfields --points points.csv
checks=$((checks + 1))
[ $rc -eq 0 ] || fail "rerun exited $rc: $(cat "$T/out")"
[ ! -e report/stale.png ] || fail "the old report's stale.png is still there"
[ ! -e report/damage_substations.png ] || fail "a report without --damage kept the damage plot"
expect_in $R "No damage assessment: the study names no ASSETS."

# ---- a study with only its run's summary and its case ----------------------------------------
cd "$T" && mkdir -p bare/run && cd bare || exit 1
printf '[domain]\ndim = 2\ndx = 0.1\n[run]\nt_end = 1\n' >case.ini
printf 'steps = 10\nparticles = 100\nt = 1\nwall_s = 0.5\nthreads = 1\n' >run/summary.txt
run_report
checks=$((checks + 1))
[ $rc -eq 0 ] || fail "bare study exited $rc: $(cat "$T/out")"
expect_in report/index.md "# spate study report: bare" "| particles (at the end) | 100 |" \
    "| volume balance | not computed: the case has no inlet or outlet |" \
    "No flood maps: the study has no terrain (a lab case)." \
    "No hydrographs: no run/sections.csv (the case has no \`[section:NAME]\`)." \
    "No gauge table: the study names no POINTS." \
    "No monitor series: no run/monitors.csv (the case has no \`[outputs] points\`)." \
    "No damage assessment: the study names no ASSETS."
checks=$((checks + 1))
links_ok report
# options that name files not there: their parts say so, the page is still made
run_report --maps maxfields --points points.csv --damage damage --include gauges.md
checks=$((checks + 1))
[ $rc -eq 0 ] || fail "missing optional inputs exited $rc: $(cat "$T/out")"
expect_in report/index.md "No flood maps: maxfields/ holds no PNG quicklook" \
    "No gauge table: points.csv not found (spate-points not run)." \
    "No damage assessment: damage/summary.md not found (spate-damage not run)." \
    "gauges.md not found: left out."

# names: --name is the title; two points whose names make the same file name get two files
mkdir -p run && printf 'time_s,id,depth_m\n0,G 4,0\n0,G_4,0\n1,G 4,1\n1,G_4,2\n' >run/monitors.csv
run_report --name "Valley/test 2"
checks=$((checks + 1))
[ $rc -eq 0 ] || fail "names: exited $rc: $(cat "$T/out")"
expect_in report/index.md "# spate study report: Valley/test 2" "](monitor_G_4.png)" "](monitor_G_4_2.png)" \
    "Monitor point G 4: water depth" "Monitor point G_4: water depth"
checks=$((checks + 1))
links_ok report
finish report_parts
