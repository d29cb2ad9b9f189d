#!/bin/bash
# Black-box test of spate-maxfields on a known grid series (tests/stage/maxfields_mkgrids.c: 6 x 4
# cells of 10 m in EPSG:32632, 3 times): every GeoTIFF is a Cloud-Optimized GeoTIFF GDAL opens
# with the CRS, extent, nodata, compression and tiling, and no .aux.xml beside it; its cells
# equal the fields of grids.h5, nodata where the rule of each raster says dry (cell by cell); its
# stored statistics equal those of the known cells; the hazard rating and classes equal the
# values computed by hand, the class names are in the file; terrain.tif is the terrain;
# depth_<t>/q_<t> take the nearest series time; series_depth.nc and series_q.nc carry the CRS,
# the CF time axis and every value of the series; a 40-column grid gets one overview level,
# averaged over the cells with a value; the PNG quicklooks are valid; without a series the
# hazard comes from the maxima (and says so) and no NetCDF is written.
#   tests/stage/maxfields_rasters.sh   (KEEP=1 keeps the scratch folder)
source "$(dirname "$0")/maxfields_common.bash"

"$MK" "$T/grids.h5" || { echo "maxfields_rasters: helper failed"; exit 1; }
O=$T/out

# ---- the run
checks=$((checks + 1))
"$BIN" --grids "$T/grids.h5" --outdir "$O" --times 20,31 >"$T/log" 2>&1
rc=$?
[ $rc -eq 0 ] || { echo "FAIL: run exited $rc: $(cat "$T/log")"; exit 1; }
TIFS="max_depth max_q max_speed max_level arrival_time time_of_max_depth wet_duration
      hazard_rating hazard_class terrain depth_20 q_20 depth_31 q_31"
for f in $TIFS; do [ -s "$O/$f.tif" ] || fail "$f.tif not written"; done
for f in series_depth series_q; do [ -s "$O/$f.nc" ] || fail "$f.nc not written"; done
ls "$O"/*.aux.xml >/dev/null 2>&1 && fail "side-cars written: $(ls "$O"/*.aux.xml)"
for f in max_depth max_speed arrival_time hazard_class; do
    [ -s "$O/$f.png" ] || fail "$f.png not written"
done
ls "$O"/*.tmp* >/dev/null 2>&1 && fail "tmp files left: $(ls "$O"/*.tmp*)"
grep -q "depth_31.tif (series time 30 s, nearest to 31 s)" "$T/log" ||
    fail "no nearest-time line for depth_31: $(cat "$T/log")"
grep -q "hazard_rating: max over the 3 series times" "$T/log" || fail "no hazard method line"
grep -q "max_depth.tif: min 0.15 max 1.5 .* over 21 wet cells, area 2100 m2" "$T/log" ||
    fail "max_depth summary: $(grep max_depth.tif "$T/log")"
grep -q "terrain.tif: min 100 max 105 mean 102.6 m over 23 terrain cells" "$T/log" ||
    fail "terrain summary: $(grep terrain.tif "$T/log")"
grep -q "series_depth.nc: 3 times from 10 to 30 s, 6 x 4 cells, [0-9]* bytes" "$T/log" ||
    fail "series_depth summary: $(grep series_depth "$T/log")"
grep -q "hazard_class.tif: low 19 cells .* significant 1 cell (100 m2), extreme 1 cell" "$T/log" ||
    fail "hazard_class summary: $(grep hazard_class.tif "$T/log")"

# ---- GeoTIFF structure: COG, CRS, extent, nodata, type, compression, tiles, unit, statistics;
# no overviews on a grid of 6 cells a side (the rule: levels whose largest side stays >= 16)
for f in $TIFS; do
    checks=$((checks + 1))
    info=$(gdalinfo "$O/$f.tif" 2>&1) || { fail "$f.tif: gdalinfo failed: $info"; continue; }
    for want in 'PROJCRS["WGS 84 / UTM zone 32N"' "Size is 6, 4" \
        "Upper Left  (  500000.000, 5000040.000)" "Lower Right (  500060.000, 5000000.000)" \
        "Pixel Size = (10.000000000000000,-10.000000000000000)" "COMPRESSION=DEFLATE" \
        "LAYOUT=COG" "Block=256x256" "SPATE_FIELD=$f" "STATISTICS_MINIMUM=" "STATISTICS_MAXIMUM=" \
        "STATISTICS_MEAN=" "STATISTICS_STDDEV="; do
        case $info in *"$want"*) ;; *) fail "$f.tif: gdalinfo lacks '$want'" ;; esac
    done
    case $info in *Overviews*) fail "$f.tif: overviews on a 6 x 4 grid" ;; esac
    if [ "$f" = hazard_class ]; then
        for want in "Type=Byte" "NoData Value=255" "ColorInterp=Palette" "CLASS_0=dry" \
            "CLASS_1=low (caution)" "CLASS_4=extreme (danger for all)" "1: 255,237,160,255"; do
            case $info in *"$want"*) ;; *) fail "$f.tif: gdalinfo lacks '$want'" ;; esac
        done
    else
        for want in "Type=Float32" "NoData Value=-9999" "Description = "; do
            case $info in *"$want"*) ;; *) fail "$f.tif: gdalinfo lacks '$want'" ;; esac
        done
    fi
done
gdalinfo "$O/max_depth.tif" | grep -q "Unit Type: m$" || fail "max_depth.tif: unit is not m"
gdalinfo "$O/terrain.tif" | grep -q "Unit Type: m$" || fail "terrain.tif: unit is not m"
gdalinfo "$O/arrival_time.tif" | grep -q "Unit Type: s$" || fail "arrival_time.tif: unit is not s"
gdalinfo "$O/q_20.tif" | grep -q "TIME_S=20$" || fail "q_20.tif: no TIME_S=20"

# ---- every cell equals grids.h5, nodata (-9999) where there is no terrain, where the field is
# NaN and where the raster's rule says dry
# same FILE DUMPFIELD [MASKFIELD] [BAND]: compares band BAND (default 1) of FILE with the helper's
# dump of grids.h5's DUMPFIELD; with MASKFIELD, cells where its dump is 0 or NaN are nodata
same() {
    local file=$1 key=${1%.*}_${4:-1}
    checks=$((checks + 1))
    gdal_translate -q -b "${4:-1}" -of XYZ "$O/$file" "$T/$key.xyz" ||
        { fail "$file: gdal_translate failed"; return; }
    "$MK" --dump "$T/grids.h5" "$2" >"$T/$key.ref" || { fail "$file: dump of $2 failed"; return; }
    "$MK" --dump "$T/grids.h5" "${3:-terrain_z}" >"$T/$key.mask" || { fail "$file: dump of $3 failed"; return; }
    local bad
    bad=$(paste -d' ' "$T/$key.xyz" "$T/$key.ref" "$T/$key.mask" | awk -v ter="$T/terrain.ref" '
        BEGIN { while ((getline z < ter) > 0) tz[n++] = z }
        { dry = $4 == "nan" || tz[NR - 1] == "nan" || $5 == "nan" || $5 == 0
          want = dry ? -9999 : $4
          d = $3 - want; if (d < 0) d = -d
          if (d > 1e-6 * (1 + (want < 0 ? -want : want))) { print "cell " NR - 1 ": " $3 " != " want; exit } }
        END { if (NR != 24) print NR " cells" }')
    [ -z "$bad" ] || fail "$file band ${4:-1} vs grids.h5 $2: $bad"
}
# nodata FILE N: FILE has N nodata cells (so that the masks above do mask)
nodata() {
    checks=$((checks + 1))
    local n
    n=$(awk '$3 == -9999 { n++ } END { print n + 0 }' "$T/${1%.*}_1.xyz")
    [ "$n" = "$2" ] || fail "$1: $n nodata cells, expected $2"
}
"$MK" --dump "$T/grids.h5" terrain_z >"$T/terrain.ref"
# dry is not a value: nodata where the water never was (max depth 0: no terrain, cell E) ...
same max_depth.tif max_depth max_depth
nodata max_depth.tif 2
same max_q.tif max_q max_depth
same max_speed.tif max_speed max_depth
same max_level.tif max_level max_depth
# ... or where the depth never reached the threshold (no arrival: no terrain, D, E)
same wet_duration.tif wet_duration arrival
nodata wet_duration.tif 3
same arrival_time.tif arrival
same time_of_max_depth.tif t_max_depth
same terrain.tif terrain_z
nodata terrain.tif 1
# depth_<T>, q_<T>: nodata where the depth is 0 at that time
same depth_20.tif depth:1 depth:1
same q_20.tif q:1 depth:1
same depth_31.tif depth:2 depth:2
same q_31.tif q:2 depth:2
nodata depth_31.tif 2

# ---- values by hand (pixel column, row)
# check FILE COL ROW WANT [TOL]
check() {
    checks=$((checks + 1))
    local v
    v=$(cval "$O/$1.tif" "$2" "$3")
    near "$v" "$4" "${5:-1e-5}" || fail "$1.tif ($2, $3) = $v, expected $4"
}
# A (1,1): d 0.2 0.6 0.4, |q| 0.1 1.0 0.2 -> HR = |q| + 0.5 d + DF: 0.2, 1.8, 0.9
check hazard_rating 1 1 1.8
check hazard_class 1 1 3
check max_depth 1 1 0.6
check max_q 1 1 1.0
check max_level 1 1 101.6
check arrival_time 1 1 10
check time_of_max_depth 1 1 20
# B (3,2): d 1.0 1.5 0.8, |q| 0.5 3 0.4 -> HR 2.0, 4.75, 1.8
check hazard_rating 3 2 4.75
check hazard_class 3 2 4
check max_speed 3 2 2
# C (2,0): d 0.02 0.1 0.3, |q| 0 0.05 0.05 -> HR 0.01, 0.1, 0.7 (DF 0.5 at 0.3 m)
check hazard_rating 2 0 0.7
check hazard_class 2 0 1
check arrival_time 2 0 20
check wet_duration 2 0 20
# generic (4,1): d up to 0.15, |q| up to 0.03 -> HR 0.105
check hazard_rating 4 1 0.105
check hazard_class 4 1 1
# D (0,3): never reaches 0.05 m -> not wet (class 0), no arrival nor wet duration; its water
# (0.02 m) is a depth, and HR = 0.5 d
check hazard_class 0 3 0
check arrival_time 0 3 -9999
check wet_duration 0 3 -9999
check max_level 0 3 100.02
check max_depth 0 3 0.02
check hazard_rating 0 3 0.01
# E (5,3): dry -> nodata everywhere but the class (0, dry) and the terrain
check max_depth 5 3 -9999
check max_q 5 3 -9999
check max_speed 5 3 -9999
check wet_duration 5 3 -9999
check hazard_rating 5 3 -9999
check hazard_class 5 3 0
check max_level 5 3 -9999
check time_of_max_depth 5 3 -9999
check terrain 5 3 105
# no terrain (0,0)
for f in max_depth hazard_rating depth_20 wet_duration; do check $f 0 0 -9999; done
check hazard_class 0 0 255
check depth_31 3 2 0.8
check q_20 1 1 1.0
# and a few straight from gdallocationinfo
for spec in "hazard_rating 3 2 4.75" "max_depth 1 1 0.6" "hazard_class 1 1 3"; do
    set -- $spec
    checks=$((checks + 1))
    v=$(val "$O/$1.tif" "$2" "$3")
    near "$v" "$4" || fail "gdallocationinfo $1.tif ($2, $3) = $v, expected $4"
done

# ---- statistics stored in the file, over the cells with a value
# stat FILE NAME WANT [TOL]: gdalinfo's STATISTICS_NAME of FILE (no .aux.xml present) is WANT
stat() {
    checks=$((checks + 1))
    local v
    v=$(gdalinfo "$O/$1.tif" 2>/dev/null | sed -n "s/^ *STATISTICS_$2=//p")
    near "${v:-none}" "$3" "${4:-1e-6}" || fail "$1.tif: STATISTICS_$2 = ${v:-none}, expected $3"
}
# ref_stats DUMP: min max mean stddev (population, as GDAL) of the values > 0 of a dump
ref_stats() { awk '$1 != "nan" && $1 > 0 { v[n++] = $1; s += $1 }
    END { m = s / n; lo = hi = v[0]; for (i = 0; i < n; i++) { d += (v[i] - m) ^ 2
          if (v[i] < lo) lo = v[i]; if (v[i] > hi) hi = v[i] }
          printf "%.9g %.9g %.9g %.9g\n", lo, hi, m, sqrt(d / n) }' "$1"; }
# max depth over its 22 cells with water: A 0.6, B 1.5, C 0.3, D 0.02, 18 x 0.15 -> mean 5.12 / 22
read -r lo hi mean sd < <(ref_stats "$T/max_depth_1.ref")
near "$mean" 0.2327273 1e-6 || fail "test set-up: max_depth reference mean $mean"
stat max_depth MINIMUM 0.02
stat max_depth MAXIMUM 1.5
stat max_depth MEAN 0.2327273
stat max_depth STDDEV "$sd"
stat max_depth VALID_PERCENT 91.67 0.01
# terrain: 100 + column over 23 cells -> mean (4 x 615 - 100) / 23
stat terrain MINIMUM 100
stat terrain MAXIMUM 105
stat terrain MEAN 102.6087 1e-4
# GDAL reads the stored statistics: gdalinfo -stats computes none and writes no .aux.xml
checks=$((checks + 1))
gdalinfo -stats "$O/max_depth.tif" 2>/dev/null | grep -q "STATISTICS_MAXIMUM=1.5$" ||
    fail "gdalinfo -stats: max_depth maximum is not 1.5"
[ -f "$O/max_depth.tif.aux.xml" ] && fail "gdalinfo -stats wrote max_depth.tif.aux.xml"

# ---- the NetCDF-CF series: CRS, grid, time axis, units, nodata, every value
for f in series_depth series_q; do
    checks=$((checks + 1))
    v=${f#series_}
    u=m
    [ "$v" = q ] && u="m2 s-1"
    info=$(gdalinfo "$O/$f.nc" 2>&1) || { fail "$f.nc: gdalinfo failed: $info"; continue; }
    for want in "Driver: netCDF" 'PROJCRS["WGS 84 / UTM zone 32N"' "Size is 6, 4" \
        "Origin = (500000.000000000000000,5000040.000000000000000)" \
        "Pixel Size = (10.000000000000000,-10.000000000000000)" "$v#grid_mapping=" \
        "NETCDF_DIM_time_VALUES={10,20,30}" "time#units=seconds since 1970-01-01 00:00:00" \
        "time#standard_name=time" "time#axis=T" "$v#units=$u" "$v#long_name=" \
        "$v#_FillValue=-9999" "x#standard_name=projection_x_coordinate" "Band 3 " \
        "NoData Value=-9999"; do
        case $info in *"$want"*) ;; *) fail "$f.nc: gdalinfo lacks '$want'" ;; esac
    done
    case $info in *"Band 4 "*) fail "$f.nc: more than 3 bands" ;; esac
    gdalinfo "NETCDF:$O/$f.nc:$v" 2>&1 | grep -q "NETCDF_DIM_time=20$" ||
        fail "NETCDF:$f.nc:$v: band 2 has no NETCDF_DIM_time=20"
done
for k in 1 2 3; do
    same series_depth.nc depth:$((k - 1)) depth:$((k - 1)) $k
    same series_q.nc q:$((k - 1)) depth:$((k - 1)) $k
done
# at t = 10 s only the cell without terrain and E are dry; C (0.02 m) is water
checks=$((checks + 1))
n=$(awk '$3 == -9999 { n++ } END { print n + 0 }' "$T/series_depth_1.xyz")
[ "$n" = 2 ] || fail "series_depth.nc band 1: $n nodata cells, expected 2"

# ---- the quicklooks are PNGs GDAL reads, RGB, with the legend beside the map
for f in max_depth max_speed arrival_time hazard_class; do
    checks=$((checks + 1))
    info=$(gdalinfo "$O/$f.png" 2>&1)
    case $info in *"Driver: PNG/"*"Band 3 "*) ;; *) fail "$f.png: not an RGB PNG: $info" ;; esac
    w=$(sed -n 's/^Size is \([0-9]*\), .*/\1/p' <<<"$info")
    [ "${w:-0}" -gt 1000 ] || fail "$f.png: width ${w:-?} leaves no room for the legend"
done

# ---- a rerun replaces the files, drops a stale .aux.xml (GDAL would prefer its statistics to
# those in the file) and, with --no-series, the older series
checks=$((checks + 1))
printf '<PAMDataset><PAMRasterBand band="1"><Metadata><MDI key="STATISTICS_MAXIMUM">99</MDI>%s\n' \
    '</Metadata></PAMRasterBand></PAMDataset>' >"$O/max_depth.tif.aux.xml"
stat max_depth MAXIMUM 99 # test set-up: the side-car wins
"$BIN" --quiet --grids "$T/grids.h5" --outdir "$O" --no-png --no-series --time-unit min >"$T/log2" 2>&1 ||
    fail "rerun failed: $(cat "$T/log2")"
[ -s "$T/log2" ] && fail "--quiet printed: $(cat "$T/log2")"
uncache
[ -f "$O/max_depth.tif.aux.xml" ] && fail "stale max_depth.tif.aux.xml kept"
stat max_depth MAXIMUM 1.5
ls "$O"/*.nc >/dev/null 2>&1 && fail "--no-series kept $(ls "$O"/*.nc)"
check arrival_time 2 0 0.333333
gdalinfo "$O/arrival_time.tif" | grep -q "Unit Type: min$" || fail "--time-unit min: unit"

# ---- --no-png writes no PNG
checks=$((checks + 1))
"$BIN" --quiet --grids "$T/grids.h5" --outdir "$T/nopng" --no-png || fail "--no-png run failed"
ls "$T/nopng"/*.png >/dev/null 2>&1 && fail "--no-png wrote PNGs"
[ -s "$T/nopng/hazard_class.tif" ] || fail "--no-png: no hazard_class.tif"

# ---- without a series: hazard from the maxima, said in the log
checks=$((checks + 1))
"$MK" "$T/noseries.h5" noseries || fail "helper noseries failed"
"$BIN" --grids "$T/noseries.h5" --outdir "$T/ns" --no-png >"$T/log3" 2>&1 ||
    fail "noseries run failed: $(cat "$T/log3")"
grep -q "no time series: max_q + 0.5 max_depth + DF(max_depth), an upper bound" "$T/log3" ||
    fail "noseries: no approximation line: $(cat "$T/log3")"
grep -q "no time series of depth and q: no series_depth.nc, series_q.nc" "$T/log3" ||
    fail "noseries: no line about the NetCDF series: $(cat "$T/log3")"
ls "$T/ns"/*.nc >/dev/null 2>&1 && fail "noseries: NetCDF written: $(ls "$T/ns"/*.nc)"
O=$T/ns
check hazard_rating 1 1 1.8
check hazard_rating 3 2 4.75
check hazard_class 2 0 1

# ---- with the solver's running maximum (max_hazard): it wins where it is above the series
checks=$((checks + 1))
"$MK" "$T/hz.h5" hazard || fail "helper hazard failed"
"$BIN" --grids "$T/hz.h5" --outdir "$T/hz" --no-png >"$T/log4" 2>&1 || fail "hazard run failed: $(cat "$T/log4")"
grep -q "running maximum over every step (max_hazard of the grids file) in 1 cells" "$T/log4" ||
    fail "hazard: no method line: $(cat "$T/log4")"
O=$T/hz
check hazard_rating 1 1 2.5
check hazard_class 1 1 4
check hazard_rating 3 2 4.75

# ---- a grid of 40 columns: one overview level (20 x 2), the average of the cells with a value
checks=$((checks + 1))
"$MK" "$T/wide.h5" wide || fail "helper wide failed"
"$BIN" --grids "$T/wide.h5" --outdir "$T/wide" --no-png >"$T/log5" 2>&1 || fail "wide run failed: $(cat "$T/log5")"
for f in max_depth hazard_class terrain; do
    gdalinfo "$T/wide/$f.tif" | grep -q "Overviews: 20x2$" || fail "wide: $f.tif has no 20x2 overview"
done
gdalinfo "$T/wide/series_depth.nc" | grep -q "Size is 40, 4" || fail "wide: series_depth.nc is not 40 x 4"
# overview cell (0, 0) over cells (0,0) no terrain, (1,0) and (0,1) 0.15, (1,1) A 0.6 -> 0.3
v=$(gdal_translate -q -oo OVERVIEW_LEVEL=0 -of XYZ "$T/wide/max_depth.tif" /vsistdout/ | awk 'NR == 1 { print $3 }')
near "${v:-none}" 0.3 || fail "wide: max_depth overview (0, 0) = ${v:-none}, expected 0.3"

finish maxfields_rasters
