/* spate-extrude: options, then extrude_build() and extrude_write() (see extrude.h).
 * Exit status: 0 written, 1 error (nothing written), 2 bad usage. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../common/cli.h"
#include "../../common/log.h"
#include "extrude.h"

/* Loads the case and the terrain, builds the scene and writes it: 0 or 1 after log_error. */
static int run(const char *case_path, const char *tpath, const char *opath) {
    case_t *c = cli_case_load(case_path);
    if (!c) return 1;
    ter_grid t;
    scene_t s;
    int rc = 1;
    if (ter_read_file(tpath, &t) == 0) {
        if (extrude_build(c, &t, &s) == 0) {
            if (extrude_write(c, tpath, &s, opath) == 0) {
                extrude_report(&s);
                log_info("%zu water bod%s on %zu x %zu cells -> %s", s.nbodies,
                         s.nbodies == 1 ? "y" : "ies", s.t.nx, s.t.ny, opath);
                rc = 0;
            }
            scene_free(&s);
        }
        ter_free(&t);
    }
    free(c);
    return rc;
}

int main(int argc, char **argv) {
    const char *tpath = "terrain.h5", *opath = "scene.h5";
    const cli_opt opts[] = {
        {.name = "terrain", .letter = 't', .arg = "FILE", .kind = CLI_STRING, .dest = &tpath,
         .help = "terrain file to read (default terrain.h5, from spate-dem)"},
        {.name = "output", .letter = 'o', .arg = "FILE", .kind = CLI_STRING, .dest = &opath,
         .help = "scene file to write (default scene.h5)"},
        {0},
    };
    const cli_spec spec = {
        .name = "extrude",
        .purpose = "Builds the scene at t = 0 on the terrain grid.",
        .about = "[region:NAME] polygons set the terrain (dig/fill), [dam:NAME] features mark "
                 "dry dam cells, and every polygon of a [water:NAME] file becomes a water body "
                 "at its level (the section's level, a feature attribute, or the flat lake "
                 "surface found in the DEM), with the bed under a flat lake rebuilt from a "
                 "thalweg on request. Prints one line per body. The scene file is written "
                 "atomically; on any error it is not changed.",
        .args = CLI_CASE,
        .opts = opts,
    };
    cli_args a;
    int rc = cli_parse(&spec, argc, argv, &a);
    if (rc != CLI_RUN) return rc;
    if (strcmp(tpath, opath) == 0)
        return cli_usage_error(&spec, "--terrain and --output name the same file '%s'", tpath);
    return run(a.case_path, tpath, opath);
}
