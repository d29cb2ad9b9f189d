#!/bin/bash
# Black-box test of spate-damage on buildings / land use (depth-damage curves), run from the
# repository root: tests/stage/damage_buildings.sh (KEEP=1 keeps the folder).
# The grid of damage_common.bash (max_depth 1.0 at cell (0,0), 0.6 at (1,1), 0.3 at (1,2)):
#   B1 residential on (1,1): depth 0.6 m, fraction 0.25 + 0.1/0.5 x 0.15 = 0.28,
#      damage 0.28 x 842 x 100 m2 = 23576 EUR 2010
#   B2 residential_landuse on (1,1) + (1,2): mean 0.45 m, max 0.6 m, fraction 0.225,
#      damage 0.225 x 168 x 200 = 7560
#   B3 commercial on (0,0): fraction 0.30, no maximum damage in the JRC file (NA): no damage
#   B4 residential on (2,2): dry
#   B5 residential on (3,0) (no terrain) + (3,1): a warning, the depth of (3,1)
#   B6 residential half off the grid east of (1,3): a warning, the depth of (1,3)
# Then a user curves file with another class attribute, and a rerun without substations.
cd "$(dirname "$0")/../.." || exit 1
. tests/stage/damage_common.bash

write_grids "$T/grids.h5"
collection "$T/blds.geojson" \
    "$(feature B1 '"class": "residential"' 500010 5000020 500020 5000030)" \
    "$(feature B2 '"class": "Residential_Landuse", "use": "house"' 500010 5000020 500030 5000030)" \
    "$(feature B3 '"class": "commercial"' 500000 5000030 500010 5000040)" \
    "$(feature B4 '"class": "residential"' 500020 5000010 500030 5000020)" \
    "$(feature B5 '"class": "residential"' 500000 5000000 500020 5000010)" \
    "$(feature B6 '"class": "residential"' 500030 5000020 500050 5000030)"
collection "$T/subs.geojson" "$(feature S1 '"type": "HV"' 500000 5000030 500010 5000040)"
write_case "$T/case.ini" "buildings = blds.geojson" "substations = subs.geojson"

checks=$((checks + 1))
run_damage --grids grids.h5 case.ini
[ $rc -eq 0 ] || fail "good case exited $rc: $(cat "$T/out")"
expect_in "$T/out" "6 buildings / land-use polygons: 3 flooded, damage 31136 EUR 2010" \
    "class commercial has no maximum damage (NA)" "feature 'B5': 50 % of its area lies on cells without terrain" \
    "feature 'B6': 50 % of its area lies outside the grid"
D=$T/damage
expect_in "$D/buildings.csv" "id,class,area_m2,n_cells,depth_mean_m,depth_max_m,damage_frac,max_damage_per_m2,damage,currency" \
    "B1,residential,100.00,1,0.6000,0.6000,0.280000,842.00,23576.00,EUR 2010" \
    "B2,residential_landuse,200.00,2,0.4500,0.6000,0.225000,168.00,7560.00,EUR 2010" \
    "B3,commercial,100.00,1,1.0000,1.0000,0.300000,,,EUR 2010" \
    "B4,residential,100.00,1,0.0000,0.0000,0.000000,842.00,0.00,EUR 2010" \
    "B5,residential,200.00,1,0.0000,0.0000,0.000000,842.00,0.00,EUR 2010" \
    "B6,residential,200.00,1,0.0000,0.0000,0.000000,842.00,0.00,EUR 2010"
plain_csv "$D/buildings.csv" \
    "id,class,area_m2,n_cells,depth_mean_m,depth_max_m,damage_frac,max_damage_per_m2,damage,currency"

checks=$((checks + 1))
expect_in "$D/summary.md" "6 polygons (blds.geojson), 3 flooded; damage **31136 EUR 2010**" \
    "| B1 | residential | 0.600 | 0.280 | 23576 |" "| B2 | residential_landuse | 0.450 | 0.225 | 7560 |" \
    "1 polygon of classes without a maximum damage (NA) is not counted" \
    "(curves jrc_europe.csv, spate's default: JRC global flood depth-damage functions Europe"
grep -q "$ROOT" "$D/summary.md" && fail "summary.md holds the machine's path $ROOT: $(grep "$ROOT" "$D/summary.md")"

# the buildings' style: B3's damage is not defined (no maximum damage): a class of its own
checks=$((checks + 1))
stored_qml "$D/assets.gpkg" buildings >"$T/blds.qml"
xmllint --noout "$T/blds.qml" 2>"$T/xml" || fail "the stored style is not well-formed XML: $(cat "$T/xml")"
expect_in "$T/blds.qml" '<range lower="-1" upper="-1" symbol="0" label="damage not defined' \
    'label="17682 - 23576 EUR 2010"'
[ "$(grep -c '<range ' "$T/blds.qml")" -eq 6 ] || fail "buildings' style: not 6 classes"

checks=$((checks + 1))
ogrinfo -ro -al -q "$D/assets.gpkg" buildings >"$T/ogr" 2>&1 || fail "ogrinfo failed: $(cat "$T/ogr")"
expect_in "$T/ogr" "name (String) = B2" "class (String) = Residential_Landuse" \
    "dmg_class (String) = residential_landuse" "fraction (Real) = 0.225" "damage (Real) = 7560" \
    "depth_max_m (Real) = 0.6" "currency (String) = EUR 2010" "damage (Real) = (null)"
ogrinfo -ro -q "$D/assets.gpkg" >"$T/ogr" 2>&1
expect_in "$T/ogr" "substations (Polygon)" "buildings (Polygon)"

# a user curves file: another class attribute, currency and price year
checks=$((checks + 1))
cat >"$T/my_curves.csv" <<'EOF'
# my curves
source,survey 2020
currency,USD
price_year,2020
depth_m,house
max_damage_m2,1000
0,0
2,1
EOF
collection "$T/houses.geojson" "$(feature H1 '"use": "House"' 500010 5000020 500020 5000030)"
write_case "$T/user.ini" "buildings = houses.geojson" "class_attribute = use" "curves = my_curves.csv"
run_damage --grids grids.h5 user.ini
[ $rc -eq 0 ] || fail "user curves exited $rc: $(cat "$T/out")"
expect_in "$D/buildings.csv" "H1,house,100.00,1,0.6000,0.6000,0.300000,1000.00,30000.00,USD 2020"
expect_in "$D/summary.md" "(curves my_curves.csv: survey 2020;"
# the substations of the previous run are gone (they are not in this case)
[ -e "$D/substations.csv" ] && fail "stale substations.csv left after a run without substations"
[ -e "$D/substations_summary.csv" ] && fail "stale substations_summary.csv left"
ogrinfo -ro -q "$D/assets.gpkg" >"$T/ogr" 2>&1
grep -q "substations" "$T/ogr" && fail "assets.gpkg still has a substations layer"

# SPATE_DATA names the folder of the default curves
checks=$((checks + 1))
mkdir -p "$T/data/damage"
sed 's/^currency,EUR$/currency,CHF/' data/damage/jrc_europe.csv >"$T/data/damage/jrc_europe.csv"
(cd "$T" && SPATE_DATA="$T/data" "$BIN" --grids grids.h5 --outdir chf case.ini >"$T/out" 2>&1) ||
    fail "SPATE_DATA run failed: $(cat "$T/out")"
expect_in "$T/chf/buildings.csv" "CHF 2010"

finish damage_buildings
