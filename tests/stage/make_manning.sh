#!/bin/bash
# pipelines/rules.mk and a terrain study's Manning map (MANNING := the [terrain] manning_map
# file): with every product up to date `make -q` exits 0; a newer map makes `make -n` list
# spate-dem and the stages after it, and `make -q` exit 1. Dry runs only: the products are
# empty files with their mtimes set, no stage runs and nothing is written.
set -u
source "$(dirname "$0")/../lib.bash"
unset MAKEFLAGS MFLAGS MAKELEVEL MAKEOVERRIDES
for b in dem extrude perimeter particles solve maxfields qgis; do
    need_bin STAGE_BIN "$ROOT/bin/spate-$b"
done
cd "$T" || exit 1
printf 'SPATE := %s\nDEM := dem.tif\nMANNING := n.geojson\ninclude $(SPATE)/pipelines/rules.mk\n' \
    "$ROOT" >Makefile
printf '[domain]\ndim = 3\ndx = 10\n[run]\nt_end = 1\n[terrain]\ndem = dem.tif\nmanning_map = n.geojson\n' \
    >case.ini
touch dem.tif n.geojson
make .spate/dem.ini >make.log 2>&1 || { cat make.log; exit 1; } # the section copies
mkdir -p run maxfields
touch -d '-10 min' case.ini dem.tif n.geojson .spate/*.ini
touch terrain.h5 scene.h5 boundary.h5 particles.h5 run/summary.txt maxfields/max_depth.tif study.qgs

make -q >out 2>&1 || fail "up to date: make -q exited $?: $(cat out)"
touch -d '+1 min' n.geojson
make -q >out 2>&1 && fail "a newer Manning map: make -q exited 0"
make -n >out 2>&1 || fail "make -n failed: $(cat out)"
for s in dem extrude perimeter particles solve maxfields qgis; do
    grep -q "bin/spate-$s " out || fail "a newer Manning map: make -n does not list spate-$s: $(cat out)"
done
[ -z "$(find . -newer n.geojson)" ] || fail "the dry runs wrote $(find . -newer n.geojson)"

checks=3
finish make_manning
