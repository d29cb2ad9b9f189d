/* spate-solve: runs the SPH solver on particles.h5 + boundary.h5 as the case file says. */
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include "cli.h"
#include "log.h"
#include "solver.h"

/* libgomp reads its wait policy once, before main. By default idle threads spin for about
 * 300,000 rounds at every barrier, which on a machine busy with other work made a run 10-20
 * times slower (measured, 400 steps of the a/dx = 80 dam break, 2 threads, load 6 on 2 cores:
 * 73 s spinning, 8.1 s with GOMP_SPINCOUNT=10000, 3.7 s passive); on an idle machine a short
 * spin is as fast as the long one (1.52 s with 30,000 against 1.50 s, passive 1.65 s). Unless
 * the user chose, the solver restarts itself with GOMP_SPINCOUNT=30000. */
static void main_wait_policy(char **argv) {
    if (getenv("OMP_WAIT_POLICY") || getenv("GOMP_SPINCOUNT")) return;
    if (setenv("GOMP_SPINCOUNT", "30000", 1)) return;
    execv("/proc/self/exe", argv);
    /* no /proc: carry on with the default policy */
}

/* Sets the solver up from its files and runs it, fresh or from the checkpoint: 0, or 1 after
 * log_error (an error or an instability). */
static int run(solver *s, int restart) {
    if (!s->threads) s->threads = omp_get_max_threads();
    int rc = sol_setup(s);
    if (!rc)
        rc = restart ? out_restart(s) || flood_restart(s) || monitor_restart(s) || inout_restart(s)
                     : out_clean_run(s);
    if (!rc) rc = out_write_boundary_xdmf(s);
    if (!rc) rc = sol_run(s);
    sol_free(s);
    return rc ? 1 : 0;
}

int main(int argc, char **argv) {
    main_wait_policy(argv);
    static solver s;
    s.part_path = "particles.h5";
    s.bnd_path = "boundary.h5";
    s.run_dir = "run";
    int restart = 0;
    const cli_opt opts[] = {
        {.name = "particles", .arg = "FILE", .kind = CLI_STRING, .dest = &s.part_path,
         .help = "initial particles (default particles.h5)"},
        {.name = "boundary", .arg = "FILE", .kind = CLI_STRING, .dest = &s.bnd_path,
         .help = "fixed frontiers (default boundary.h5)"},
        {.name = "run", .arg = "DIR", .kind = CLI_STRING, .dest = &s.run_dir,
         .help = "output directory (default run): snap_NNNNN.h5, particles.xdmf, checkpoint.h5, "
                 "summary.txt (and grids.h5 on a terrain)"},
        {.name = "restart", .kind = CLI_FLAG, .dest = &restart,
         .help = "resume from DIR/checkpoint.h5"},
        {.name = "scene", .arg = "FILE", .kind = CLI_STRING, .dest = &s.scene_path,
         .help = "terrain studies: the scene (default scene.h5), for the flood grids DIR/grids.h5"},
        {.name = "max-steps", .arg = "N", .kind = CLI_COUNT, .dest = &s.max_steps,
         .help = "stop after N steps (a checkpoint is written)"},
        {0},
    };
    const cli_spec spec = {
        .name = "solve",
        .purpose = "Runs the weakly compressible SPH solver (SA-SPH walls) of a case.",
        .about = "Idle threads spin briefly, then sleep (GOMP_SPINCOUNT=30000) unless "
                 "OMP_WAIT_POLICY or GOMP_SPINCOUNT is set; on a busy machine "
                 "OMP_WAIT_POLICY=passive is faster.\n"
                 "On an error or an instability the last good snapshot and checkpoint are kept "
                 "(exit status 1).",
        .args = CLI_CASE,
        .threads = 1,
        .quiet_help = "no progress or info lines (warnings and errors are still printed)",
        .opts = opts,
    };
    cli_args a;
    int rc = cli_parse(&spec, argc, argv, &a);
    if (rc != CLI_RUN) return rc;
    s.case_path = a.case_path;
    s.threads = a.threads;
    return run(&s, restart);
}
