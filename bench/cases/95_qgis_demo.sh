#!/bin/bash
# bench case (sourced by bench/run.sh): the demo's QGIS project opened by real QGIS.
CASES_ALL+=(qgis_demo)

# The demo study (pipelines/demo) is brought up to date by its Makefile (every stage the first
# time, about two minutes on 2 cores; later only what changed, spate-qgis among them: log
# RUNS/qgis_demo/make.log), then bench/qgis_demo.py opens its project pipelines/demo/study.qgs in
# QGIS 3.22 (Debian's qgis and python3-qgis, installed here by tools/deps.sh when missing: large,
# once; not a dependency of make test) offscreen (QT_QPA_PLATFORM=offscreen), checks that every
# layer is valid and has spate's style, and renders the project and four of its maps to PNG. The
# same in both modes. A layer without its style, an invalid one or a ramp off the map's
# statistics fails the case, naming the layer.
case_qgis_demo() {
    local mode=$1 dir=$RUNS/qgis_demo
    viewer_demo qgis_demo QGIS qgis python3-qgis || return 1
    QT_QPA_PLATFORM=offscreen analyse qgis_demo --mode "$mode" --runs "$dir" --out "$RES" \
        --project "$ROOT/pipelines/demo/study.qgs"
}
