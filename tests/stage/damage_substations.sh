#!/bin/bash
# Black-box test of spate-damage on electrical substations (SPHERA's model), run from the
# repository root: tests/stage/damage_substations.sh (KEEP=1 keeps the folder).
# A 4 x 4 grid of 10 m cells with an hourly depth series over 15 h (damage_common.bash):
#   S1 (HV) covers cell (0,0): Y = 0, 0.1, 0.3, 1.0, 0.2 m at 0..4 h; out of service from 2 h
#      (Y = 0.3 > 0.49/1.92 = 0.2552 m) until 3 h + 11 h = 14 h: EOT 13 h; Vu(1 m) = 0.01977,
#      damage 41000 x 0.0197668 = 810.44
#   S2 (type "mv") covers cell (1,1) and the west half of (1,2): Y = (0.6 + 0.3 / 2) / 1.5 =
#      0.5 m at 2-3 h (area weighting), POS 0.96; Vu(0.5) = 0.009341, damage 153.20
#   S3 (type 3) lies dry inside cell (3,3)
# Checked through substations.csv, substations_summary.csv, summary.md and ogrinfo on
# assets.gpkg; then configured values, thresholds and restoration time.
cd "$(dirname "$0")/../.." || exit 1
. tests/stage/damage_common.bash

write_grids "$T/grids.h5"
collection "$T/subs.geojson" \
    "$(feature S1 '"type": "HV"' 500000 5000030 500010 5000040)" \
    "$(feature S2 '"type": "mv"' 500010 5000020 500025 5000030)" \
    "$(feature S3 '"type": 3' 500031 5000001 500039 5000009)"
write_case "$T/case.ini" "substations = subs.geojson"

# --help and bad usage
check_help_and_usage --grids --outdir --quiet --help

# the default model
checks=$((checks + 1))
run_damage --grids grids.h5 case.ini
[ $rc -eq 0 ] || fail "good case exited $rc: $(cat "$T/out")"
expect_in "$T/out" "3 substations: 2 out of service, damage 964 EUR-2018"
D=$T/damage
for f in substations.csv substations_summary.csv assets.gpkg summary.md; do
    [ -s "$D/$f" ] || fail "$f not written"
done
[ -e "$D/buildings.csv" ] && fail "buildings.csv written without buildings"
ls "$D"/*.tmp* >/dev/null 2>&1 && fail "tmp files left: $(ls "$D")"

checks=$((checks + 1))
expect_in "$D/substations.csv" \
    "time_s,id,type,value,currency,area_m2,y_m,y_max_m,pos_prob,out_of_service,eot_s,vu_frac,damage" \
    "3600.000,S1,HV,41000.00,EUR-2018 (HAZUS-MH via SPHERA),100.00,0.1000,0.1000,0.1920,0,0.000,0.001740,71.35" \
    "7200.000,S1,HV,41000.00,EUR-2018 (HAZUS-MH via SPHERA),100.00,0.3000,0.3000,0.5760,1,3600.000,0.005427,222.50" \
    "10800.000,S1,HV,41000.00,EUR-2018 (HAZUS-MH via SPHERA),100.00,1.0000,1.0000,1.0000,1,7200.000,0.019767,810.44" \
    "50400.000,S1,HV,41000.00,EUR-2018 (HAZUS-MH via SPHERA),100.00,0.0000,1.0000,0.0000,1,46800.000,0.019767,810.44" \
    "54000.000,S1,HV,41000.00,EUR-2018 (HAZUS-MH via SPHERA),100.00,0.0000,1.0000,0.0000,0,46800.000,0.019767,810.44" \
    "7200.000,S2,MV,16400.00,EUR-2018 (HAZUS-MH via SPHERA),150.00,0.5000,0.5000,0.9600,1,3600.000,0.009341,153.20" \
    "54000.000,S3,LV,8200.00,EUR-2018 (HAZUS-MH via SPHERA),64.00,0.0000,0.0000,0.0000,0,0.000,0.000000,0.00"
rows=$(grep -c '^[0-9]' "$D/substations.csv")
[ "$rows" -eq 48 ] || fail "substations.csv: $rows rows, expected 3 x 16"
plain_csv "$D/substations.csv" \
    "time_s,id,type,value,currency,area_m2,y_m,y_max_m,pos_prob,out_of_service,eot_s,vu_frac,damage"
plain_csv "$D/substations_summary.csv" "id,type,value,currency,area_m2,n_cells,y_max_m,t_y_max_s,vu_frac,damage,n_outages,out_from_s,restored_s,out_at_end,eot_s,y_peak_m,pos_peak_prob,vu_peak_frac,damage_peak"

checks=$((checks + 1))
expect_in "$D/substations_summary.csv" \
    "S1,HV,41000.00,EUR-2018 (HAZUS-MH via SPHERA),100.00,1,1.0000,10800.000,0.019767,810.44,1,7200.000,50400.000,0,46800.000,1.0000,1.0000,0.019767,810.44" \
    "S2,MV,16400.00,EUR-2018 (HAZUS-MH via SPHERA),150.00,2,0.5000,7200.000,0.009341,153.20,1,7200.000,50400.000,0,46800.000,0.5000,0.9600,0.009341,153.20" \
    "S3,LV,8200.00,EUR-2018 (HAZUS-MH via SPHERA),64.00,1,0.0000,,0.000000,0.00,0,,,0,0.000,0.0000,0.0000,0.000000,0.00"

checks=$((checks + 1))
expect_in "$D/summary.md" "**2 out of service**" "damage **964 EUR-2018 (HAZUS-MH via SPHERA)**" \
    "| S1 | HV | 7200 s (2:00:00) | 50400 s (14:00:00) | 13.00 | 1.000 |" \
    "| S2 | MV | 7200 s (2:00:00) | 50400 s (14:00:00) | 13.00 | 0.500 |" \
    "| S1 | HV | 1.000 | 0.01977 | 810 |" "Y > 0.2552 m" "POS = 1 at Y >= 0.52 m, 1.92 Y below"

# QGIS's layer_styles table: the columns QGIS 3.22 creates, one default style per layer, a
# graduated renderer on the damage with classes of equal width up to the largest (810.44)
checks=$((checks + 1))
ogrinfo -ro -so "$D/assets.gpkg" layer_styles >"$T/ogr" 2>&1 || fail "no layer_styles table: $(cat "$T/ogr")"
expect_in "$T/ogr" "FID Column = id" "f_table_catalog: String (256.0)" "f_table_schema: String (256.0)" \
    "f_table_name: String (256.0)" "f_geometry_column: String (256.0)" "styleName: String (30.0)" \
    "styleQML: String (0.0)" "styleSLD: String (0.0)" "useAsDefault: Integer(Boolean) (0.0)" \
    "description: String (0.0)" "owner: String (30.0)" "ui: String (30.0)" \
    "update_time: DateTime (0.0) DEFAULT CURRENT_TIMESTAMP" "Feature Count: 1"
ogrinfo -ro -q -sql "SELECT f_table_catalog || '|' || f_table_schema || '|' || f_table_name || '|' ||
    f_geometry_column || '|' || useAsDefault AS k FROM layer_styles" "$D/assets.gpkg" >"$T/ogr" 2>&1
expect_in "$T/ogr" "k (String) = ||substations|geom|1"
stored_qml "$D/assets.gpkg" substations >"$T/subs.qml"
xmllint --noout "$T/subs.qml" 2>"$T/xml" || fail "the stored style is not well-formed XML: $(cat "$T/xml")"
expect_in "$T/subs.qml" '<renderer-v2 type="graduatedSymbol" attr="coalesce(&quot;damage&quot;, -1)"' \
    '<range lower="0" upper="0" symbol="0" label="no damage"' \
    'lower="607.828' 'upper="810.438' 'label="608 - 810 EUR-2018 (HAZUS-MH via SPHERA)"'
[ "$(grep -c '<range ' "$T/subs.qml")" -eq 5 ] || fail "substations' style: not 5 classes"
grep -q "not defined" "$T/subs.qml" && fail "substations' style: a class for undefined damage, but every damage is defined"

checks=$((checks + 1))
ogrinfo -ro -al -q "$D/assets.gpkg" substations >"$T/ogr" 2>&1 || fail "ogrinfo failed: $(cat "$T/ogr")"
expect_in "$T/ogr" "name (String) = S2" "type (String) = mv" "dmg_type (String) = MV" \
    "eot_s (Real) = 46800" "out_from_s (Real) = 7200" "restored_s (Real) = 50400" \
    "n_cells (Integer) = 2" "area_m2 (Real) = 150" "currency (String) = EUR-2018"
ogrinfo -ro -so "$D/assets.gpkg" substations >"$T/ogr" 2>&1
expect_in "$T/ogr" "Feature Count: 3" "UTM zone 32N"

# --quiet prints nothing; a rerun replaces the outputs
checks=$((checks + 1))
run_damage --quiet --grids grids.h5 case.ini
[ $rc -eq 0 ] || fail "--quiet run exited $rc"
[ -s "$T/out" ] && fail "--quiet printed: $(cat "$T/out")"

# configured: values in kUSD, outage from POS > 0.7 (Y > 0.35 m for slope 2), 1 h restoration
checks=$((checks + 1))
write_case "$T/conf.ini" "substations = subs.geojson" "value_hv = 50" "value_mv = 20" \
    "currency = kUSD (HAZUS-MH)" "pos_slope = 2" "pos_full = 0.4" "eos_threshold = 0.7" \
    "restoration_h = 1"
run_damage --grids grids.h5 --outdir conf conf.ini
[ $rc -eq 0 ] || fail "configured case exited $rc: $(cat "$T/out")"
# S1: POS(0.3) = 0.6, POS(1.0) = 1 at 3 h: out at 3 h and 4 h, restored at 4 h
expect_in "$T/conf/substations_summary.csv" \
    "S1,HV,50.00,kUSD (HAZUS-MH),100.00,1,1.0000,10800.000,0.019767,0.99,1,10800.000,14400.000,0,7200.000," \
    "S2,MV,20.00,kUSD (HAZUS-MH),150.00,2,0.5000,7200.000,0.009341,0.19,1,7200.000,14400.000,0,10800.000,"
expect_in "$T/conf/summary.md" "kUSD (HAZUS-MH)" "within the last 1 h"

# a grids file without a depth series: the peak values, no outage times, a warning
checks=$((checks + 1))
printf 'size 4 4\ngt 500000 10 5000040 10\nmax_depth 1.0 0 0 0  0 0.6 0.3 0  0 0 0 0  0 0 0 0\n' |
    "$T/mkgrids" "$T/peak.h5" || fail "cannot write peak.h5"
run_damage --grids peak.h5 --outdir peak case.ini
[ $rc -eq 0 ] || fail "no-series case exited $rc: $(cat "$T/out")"
expect_in "$T/out" "no depth series"
expect_in "$T/peak/substations_summary.csv" \
    "S1,HV,41000.00,EUR-2018 (HAZUS-MH via SPHERA),100.00,1,1.0000,,0.019767,810.44,0,,,0,,1.0000,1.0000,0.019767,810.44"
expect_in "$T/peak/summary.md" "No depth series in the grids file"
rows=$(grep -c '^[0-9]' "$T/peak/substations.csv")
[ "$rows" -eq 0 ] || fail "peak substations.csv: $rows rows, expected none"

finish damage_substations
