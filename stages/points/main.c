/* spate-points: options, then pts_compute() and pts_write_csv() (see points.h).
 * Exit status: 0 written, 1 error (nothing written), 2 bad usage. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../common/cli.h"
#include "../../common/log.h"
#include "points.h"

/* terrain.h5 or the corrected terrain of scene.h5 */
static int read_terrain(const char *path, ter_grid *t) {
    hid_t f = h5f_open(path, "scene", 1);
    if (f >= 0) {
        int rc = ter_read_group(f, path, "terrain", t);
        h5f_close(f);
        return rc;
    }
    return ter_read_file(path, t);
}

/* Reads the terrain and the points, computes and writes the table: 0, or 1 after log_error. */
static int run(const char *points, const char *run_dir, const char *terrain, const char *out,
               double threshold) {
    ter_grid t;
    memset(&t, 0, sizeof t);
    if (read_terrain(terrain, &t)) return 1;
    vec_layer L;
    int rc = 1;
    if (vec_read(points, t.crs_wkt, &L) == 0) {
        pts_result *res = calloc(L.n ? L.n : 1, sizeof *res);
        long ns = res ? pts_compute(run_dir, &t, &L, threshold, res) : -1;
        if (ns >= 0 && pts_write_csv(out, res, L.n, threshold, ns) == 0) {
            size_t reached = 0;
            for (size_t k = 0; k < L.n; k++) reached += res[k].arrival == res[k].arrival;
            log_info("%zu points, %ld snapshots: %zu reached by the flood -> %s", L.n, ns,
                     reached, out);
            rc = 0;
        }
        free(res);
        vec_free(&L);
    }
    ter_free(&t);
    return rc;
}

int main(int argc, char **argv) {
    const char *points = NULL, *run_dir = "run", *terrain = "scene.h5", *out = "points.csv";
    double threshold = 0.1;
    const cli_opt opts[] = {
        {.name = "points", .letter = 'p', .arg = "FILE", .kind = CLI_STRING, .dest = &points,
         .flags = CLI_REQUIRED, .help = "points (required)"},
        {.name = "run", .letter = 'r', .arg = "DIR", .kind = CLI_STRING, .dest = &run_dir,
         .help = "run directory with snap_*.h5 (default run)"},
        {.name = "terrain", .letter = 't', .arg = "FILE", .kind = CLI_STRING, .dest = &terrain,
         .help = "terrain.h5 or scene.h5 (default scene.h5)"},
        {.name = "output", .letter = 'o', .arg = "FILE", .kind = CLI_STRING, .dest = &out,
         .help = "CSV to write (default points.csv)"},
        {.name = "threshold", .letter = 'd', .arg = "M", .kind = CLI_POSITIVE, .dest = &threshold,
         .expect = "a depth > 0 (m)", .help = "depth that counts as arrival (default 0.1 m)"},
        {0},
    };
    const cli_spec spec = {
        .name = "points",
        .purpose = "Flood arrival time and maximum water level at the points of a vector file.",
        .about = "The points are read from any OGR format, in the terrain's CRS; the times from "
                 "the snapshots of a run. The water level at a point is the highest particle top "
                 "(z + dx/2) within a plan distance h; the depth is that level minus the "
                 "terrain. The time resolution is the snapshot interval.",
        .args = CLI_NO_CASE,
        .quiet_help = "no summary line (warnings and errors are still printed)",
        .opts = opts,
    };
    cli_args a;
    int rc = cli_parse(&spec, argc, argv, &a);
    if (rc != CLI_RUN) return rc;
    return run(points, run_dir, terrain, out, threshold);
}
