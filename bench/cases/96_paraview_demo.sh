#!/bin/bash
# bench case (sourced by bench/run.sh): the demo's XDMF indexes opened by real ParaView.
CASES_ALL+=(paraview_demo)

# The demo study (pipelines/demo) is brought up to date by its Makefile (log
# RUNS/paraview_demo/make.log), then bench/paraview_demo.py, run by pvpython (Debian's paraview
# and python3-paraview 5.11, installed here by tools/deps.sh when missing: large, once; not a
# dependency of make test), opens run/particles.xdmf and run/boundary.xdmf with ParaView's XDMF
# Reader and checks their timesteps, points, cells and arrays against the snapshot and boundary
# files, and the map origin they state. The same in both modes; a failed check fails the case,
# naming the index.
case_paraview_demo() {
    local mode=$1 dir=$RUNS/paraview_demo
    viewer_demo paraview_demo ParaView paraview python3-paraview || return 1
    say "paraview_demo ($mode): pvpython bench/paraview_demo.py"
    pvpython bench/paraview_demo.py --study "$ROOT/pipelines/demo" --out "$RES" \
        >"$dir/pvpython.log" 2>&1 && return 0
    grep -v '^$' "$dir/pvpython.log" | tail -5 | sed 's/^/    /'
    say "FAILED analysis of paraview_demo"
    echo "paraview_demo: analysis failed" >>"$FAILS"
    return 1
}
