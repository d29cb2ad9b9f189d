#!/bin/bash
# bench case (sourced by bench/run.sh): solver cost against particle count, threads and memory
# (the targets of docs/speed.md: linear cost from 10^4 to 10^6 particles, 2 threads against 1,
# bytes per particle).
CASES_ALL+=(scaling)

# The 3D SPHERIC Test 2 box of case 50 (db3d_case) at W/dx = 25, 36, 53, 78, 114 (about 1.0e4,
# 3.1e4, 1.0e5, 3.2e5 and 1.0e6 particles) and the 2D dam break of case 10 (db2d_case) at
# a/dx = 80, 250 and 700 (1.3e4, 1.25e5, 9.8e5 particles), each for a fixed number of steps from
# rest (--max-steps, about 1-2.5 s of solver time each on 2 cores). Time per particle-step, from
# summary.txt: steady = (wall_s - output_wall_s - first_step_wall_s) / ((steps - 1) x particles),
# the loop's wall time less the snapshot and checkpoint writes and less the first step, which
# carries the one-off first touch of the work arrays and the full sort from the generator's order
# (2-3 steady steps' worth); bench/scaling.py reports the whole loop's beside it. 1 thread against
# 2 (whole loops) at the 3D 1e5 and the 2D 1.3e4 sizes, and
# there 1 thread pinned to each CPU in turn (taskset): on this VM the two vCPUs often run at
# different speeds, which bounds what 2 threads can gain (bench/scaling.py reports the bound),
# and the core-to-core latency just before and after each 2-thread run (bench/pingpong.c): the
# hypervisor places the two vCPUs near (70-90 ns) or far apart (230-250 ns), minute by minute,
# and every barrier and hand-over of data between the threads pays it.
# Memory: peak resident set of each run (/usr/bin/time), and its slope against the particle count
# between the smallest and the largest 3D run (bytes per particle, fixed costs removed).
# Every run is repeated SCALING_REPEAT times (default 5; each repeat goes round all the sizes,
# and the 1-thread runs follow their 2-thread twins) and bench/scaling.py keeps the fastest of
# each: this machine's speed drifts by 20-40 % within minutes, and the best of a few runs spread
# over the case's time is the least disturbed. Measured cost (2 cores): ~3 min.
SCALING_3D="25:400 36:150 53:50 78:16 114:8"
SCALING_2D="80:1000 250:100 700:14"
SCALING_REPEAT=${SCALING_REPEAT:-5}

scaling_run() { # scaling_run DIR RUN THREADS STEPS [CPU]: CPU pins the run to that CPU
    local dir=$1 run=$2 threads=$3 steps=$4 pin=()
    [ -n "${5:-}" ] && pin=(taskset -c "$5")
    (cd "$dir" && /usr/bin/time -f "%M" -o "$run.rss" "${pin[@]}" \
        "$SOLVE" --threads "$threads" --max-steps "$steps" --quiet --run "$run" case.ini) \
        >"$dir/$run.log" 2>&1
}

# the CPUs a pinned run can use: the first two, when there are two and taskset is here
scaling_cpus() {
    command -v taskset >/dev/null && [ "$(nproc)" -ge 2 ] && echo "0 1"
}

# the core-to-core latency now (bench/pingpong.c) appended to FILE, when the probe is here and
# there are two CPUs to probe
scaling_latency() {
    [ -n "${PINGPONG:-}" ] && [ -n "$(scaling_cpus)" ] && "$PINGPONG" 0 1 >>"$1" 2>/dev/null
    return 0
}

scaling_one() { # scaling_one DIR STEPS WITH_1T SFX: one repeat of one size (run$SFX ...)
    local dir=$1 steps=$2 with1t=$3 sfx=$4 cpu ok=0
    # the sizes that compare threads: the latency just before and just after the 2-thread run
    # (run$SFX.pp), which it depends on (docs/speed.md)
    [ -n "$with1t" ] && { rm -f "$dir/run$sfx.pp"; scaling_latency "$dir/run$sfx.pp"; }
    scaling_run "$dir" "run$sfx" 2 "$steps" || ok=1
    [ -n "$with1t" ] && scaling_latency "$dir/run$sfx.pp"
    if [ -n "$with1t" ]; then
        scaling_run "$dir" "run_1t$sfx" 1 "$steps" || ok=1
        for cpu in $(scaling_cpus); do
            scaling_run "$dir" "run_cpu$cpu$sfx" 1 "$steps" "$cpu" || ok=1
        done
    fi
    return $ok
}

case_scaling() {
    local base=$RUNS/scaling ok=0 item n steps dir k sfx size sizes=()
    mkdir -p "$base"
    # every size's case and particles first; then each repeat goes round all the sizes, so
    # that every size is sampled across the case's whole time and no size gets only a slow
    # spell of the machine
    for item in $SCALING_3D; do
        n=${item%%:*} steps=${item##*:} dir=$base/3d_wdx$n
        mkdir -p "$dir"
        DB3D_OUT=1 db3d_case "$n" >"$dir/case.ini"
        (cd "$dir" && "$PARTICLES" case.ini) >"$dir/particles.log" 2>&1 || { ok=1; continue; }
        sizes+=("$dir|$steps|$([ "$n" = 53 ] && echo 1)")
    done
    for item in $SCALING_2D; do
        n=${item%%:*} steps=${item##*:} dir=$base/2d_adx$n
        mkdir -p "$dir"
        DB2D_OUT=1 db2d_case "$n" 2 >"$dir/case.ini"
        (cd "$dir" && "$PARTICLES" case.ini) >"$dir/particles.log" 2>&1 || { ok=1; continue; }
        sizes+=("$dir|$steps|$([ "$n" = 80 ] && echo 1)")
    done
    for k in $(seq "$SCALING_REPEAT"); do
        sfx=""
        [ "$k" -gt 1 ] && sfx="_r$k"
        for size in "${sizes[@]}"; do
            IFS='|' read -r dir steps n <<<"$size"
            scaling_one "$dir" "$steps" "$n" "$sfx" || ok=1
        done
    done
    analyse scaling --runs "$base" --out "$RES" || ok=1
    rm -f "$base"/*/run*/snap_*.h5 "$base"/*/run*/checkpoint.h5 "$base"/*/particles.h5
    return $ok
}
