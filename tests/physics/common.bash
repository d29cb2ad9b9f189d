# Shared helpers of the physics tests (sourced, not run: the runner only runs *.sh).
# Sources tests/lib.bash (ROOT, T, fail, finish, OMP_WAIT_POLICY); sets PARTICLES, SOLVE, ANALYZE
# (absolute paths) and REF (data/reference).
# run_case DIR [spate-solve options]: builds DIR/case.ini with spate-particles in DIR and runs
# spate-solve into DIR/run; prints the wall time; returns non-zero on failure, and when the run's
# wall reflections (summary.txt: particles the frontier guard had to put back from behind a
# face) exceed MAX_REFLECTIONS (default 0: a lab case's walls hold the water by their SA-SPH
# terms alone, the guard is the last resort).
source "$(dirname "${BASH_SOURCE[0]}")/../lib.bash"
need_bin PARTICLES "$ROOT/bin/spate-particles"
need_bin SOLVE "$ROOT/bin/spate-solve"
need_bin ANALYZE "$ROOT/build/tests/analyze" "run make build/tests/analyze first"
REF=$ROOT/data/reference

run_case() {
    local dir=$1
    shift
    local t0 t1 rc
    (cd "$dir" && "$PARTICLES" --quiet case.ini) || {
        echo "spate-particles failed on $dir/case.ini"
        return 1
    }
    t0=$(date +%s.%N)
    (cd "$dir" && "$SOLVE" --quiet --run run "$@" case.ini)
    rc=$?
    t1=$(date +%s.%N)
    echo "spate-solve $(basename "$dir"): exit $rc, wall $(awk "BEGIN{printf \"%.1f\", $t1 - $t0}") s, $(grep -E '^(steps|particles|reflections) =' "$dir/run/summary.txt" 2>/dev/null | tr '\n' ' ')"
    [ $rc -eq 0 ] || return $rc
    local refl
    refl=$(sed -n 's/^reflections = //p' "$dir/run/summary.txt" 2>/dev/null)
    if [ -n "$refl" ] && [ "$refl" -gt "${MAX_REFLECTIONS:-0}" ]; then
        echo "FAIL: $(basename "$dir"): $refl wall reflections, more than ${MAX_REFLECTIONS:-0}"
        return 1
    fi
    return 0
}

# tank_case DIR DIM DX TANK_BOX BLOCK_NAME BLOCK_BOX < LINES: makes DIR and writes DIR/case.ini:
# [domain] dim DIM and dx DX, a box wall [wall:tank] TANK_BOX open at the top, the water block
# [block:BLOCK_NAME] BLOCK_BOX, then the lines read from stdin (comments, [run], other sections;
# walls and blocks there come after the tank and its block, as the solver numbers them).
tank_case() {
    mkdir -p "$1"
    {
        printf '[domain]\ndim = %s\ndx = %s\n' "$2" "$3"
        printf '\n[wall:tank]\nbox = %s\nopen = top\n' "$4"
        printf '\n[block:%s]\nbox = %s\n\n' "$5" "$6"
        cat
    } >"$1/case.ini"
}

# dambreak_case DIR DX < SECTIONS: tank_case for the 2D dam break of dambreak_2d.sh: a column
# a = 1 m wide and 2a high against the left wall of a tank 15a long and 2.5a high.
dambreak_case() { tank_case "$1" 2 "$2" "0 0 15 2.5" column "0 0 1 2"; }

# still_tank_case DIR DX < SECTIONS: tank_case for the still water of still_water_2d.sh: a tank
# 1 m wide and 0.8 m high holding water 0.5 m deep.
still_tank_case() { tank_case "$1" 2 "$2" "0 0 1 0.8" water "0 0 1 0.5"; }

# valley_case DIR CLIP < SECTIONS: makes DIR and writes DIR/case.ini: the demo valley
# (data/demo/valley.tif) clipped to CLIP (xmin ymin xmax ymax), dx 4 m, its reservoir behind its
# dam, and the sections read from stdin ([run] at least).
valley_case() {
    mkdir -p "$1"
    {
        printf '[domain]\ndim = 3\ndx = 4\n'
        printf '[terrain]\ndem = %s\nclip = %s\n' "$ROOT/data/demo/valley.tif" "$2"
        printf '[water:reservoir]\npolygons = %s\n' "$ROOT/data/demo/reservoir.geojson"
        printf '[dam:dam]\npolygons = %s\n' "$ROOT/data/demo/dam.geojson"
        cat
    } >"$1/case.ini"
}

# terrain_stages DIR: runs spate-dem, spate-extrude, spate-perimeter and spate-particles on
# DIR/case.ini, in DIR; returns non-zero when one fails.
terrain_stages() {
    (cd "$1" && "$ROOT/bin/spate-dem" --quiet case.ini && "$ROOT/bin/spate-extrude" --quiet case.ini &&
        "$ROOT/bin/spate-perimeter" --quiet --scene scene.h5 case.ini && "$PARTICLES" --quiet case.ini)
}

# morris_channel_case DIR DX PERIOD WALL_X0 WALL_X1 BODY_FORCE TOP_VELOCITY < LINES: makes DIR and
# writes DIR/case.ini: the 2D channel of Morris, Fox & Zhu (1997), L = 1e-3 m of water between
# no-slip walls at y = 0 and y = L (polylines from x = WALL_X0 to WALL_X1; the top one moving at
# TOP_VELOCITY), periodic in x over [0, PERIOD), rho0 = 1000, nu = 1e-6, c0 = 2.5e-4, no gravity,
# BODY_FORCE, no artificial viscosity, no partial smoothing; then the lines read from stdin.
morris_channel_case() {
    mkdir -p "$1"
    {
        printf '[domain]\ndim = 2\ndx = %s\nperiodic_x = 0 %s\n\n' "$2" "$3"
        printf '[fluid]\nrho0 = 1000\nnu = 1e-6\nc0 = 2.5e-4\ngravity = 0 0\nbody_force = %s\n\n' "$6"
        printf '[numerics]\nalpha = 0\ntheta_u = 0\ntheta_p = 0\n\n'
        printf '[wall:bottom]\npolyline = %s 0  %s 0\nslip = no\n\n' "$4" "$5"
        printf '[wall:top]\npolyline = %s 1e-3  %s 1e-3\nslip = no\nvelocity = %s\n\n' "$4" "$5" "$7"
        printf '[block:water]\nbox = 0 0 %s 1e-3\n\n' "$3"
        cat
    } >"$1/case.ini"
}

# morris_profiles RUN REF MAX_L2_T MAX_L2_STEADY: analyze profile of u_x(y) in RUN against REF's
# column u_t0.1125s at t = 0.1125 s (L2 error at most MAX_L2_T) and its column u_steady at
# t = 1.0 s (at most MAX_L2_STEADY); runs both, returns non-zero when either fails.
morris_profiles() {
    local rc=0
    "$ANALYZE" profile "$1" --ref "$2" \
        --column u_t0.1125s --time 0.1125 --axis y --component x --max-l2 "$3" || rc=1
    "$ANALYZE" profile "$1" --ref "$2" \
        --column u_steady --time 1.0 --axis y --component x --max-l2 "$4" || rc=1
    return $rc
}
