/* spate-particles: options, then particles_build() and particles_write() (see particles.h).
 * Exit status: 0 written, 1 error (nothing written), 2 bad usage. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "log.h"
#include "particles.h"

/* The particles the case made must be a set the solver accepts (part_check): rho0 = 1e308 made
 * every pressure and density inf. 0, or -1 after log_error naming the case. */
static int particles_check_made(const case_t *c, const part_set *ps) {
    char where[1200];
    snprintf(where, sizeof where, "%s: the particles it makes", c->path);
    return part_check(ps, where);
}

/* A terrain study: scene + boundary in, particles out. */
static int terrain_main(case_t *c, const char *ppath, const char *bpath, const char *spath) {
    scene_t sc;
    boundary_set b;
    part_set ps;
    memset(&sc, 0, sizeof sc);
    if (scene_read_file(spath, &sc)) return 1;
    int rc = 1;
    if (boundary_read_file(bpath, &b) == 0) {
        if (particles_build_terrain(c, &sc, &b, &ps) == 0) {
            if (particles_check_made(c, &ps) == 0 &&
                particles_write_terrain(c, &sc, &ps, ppath, spath, bpath) == 0) {
                log_info("%zu particles, dx %g m, h %g m, c0 %g m/s, deepest column %.4g m -> %s",
                         ps.n, ps.dx, ps.h, case_sound_speed(c), c->water_column, ppath);
                rc = 0;
            }
            part_free(&ps);
        }
        boundary_free(&b);
    }
    scene_free(&sc);
    return rc;
}

/* Loads the case and builds its particles (and walls, in a lab case): 0, or 1 after
 * log_error. */
static int run(const char *case_path, const char *ppath, const char *bpath, const char *spath) {
    case_t *c = cli_case_load(case_path);
    if (!c) return 1;
    part_set ps;
    boundary_set b;
    int rc = 1;
    if (c->terrain.line) {
        rc = terrain_main(c, ppath, bpath, spath);
    } else if (particles_build(c, &ps, &b) == 0) {
        if (particles_check_made(c, &ps) == 0 && particles_write(c, &ps, &b, ppath, bpath) == 0) {
            log_info("%zu particles, %zu faces, dx %g m, h %g m, c0 %g m/s -> %s, %s", ps.n, b.nf,
                     ps.dx, ps.h, case_sound_speed(c), ppath, bpath);
            rc = 0;
        }
        part_free(&ps);
        boundary_free(&b);
    }
    free(c);
    return rc;
}

int main(int argc, char **argv) {
    const char *ppath = "particles.h5", *bpath = "boundary.h5", *spath = "scene.h5";
    const cli_opt opts[] = {
        {.name = "particles", .letter = 'p', .arg = "FILE", .kind = CLI_STRING, .dest = &ppath,
         .help = "particle file to write (default particles.h5)"},
        {.name = "boundary", .letter = 'b', .arg = "FILE", .kind = CLI_STRING, .dest = &bpath,
         .help = "boundary file to write, or to read in a terrain study (default boundary.h5)"},
        {.name = "scene", .letter = 's', .arg = "FILE", .kind = CLI_STRING, .dest = &spath,
         .help = "scene file of a terrain study (default scene.h5)"},
        {0},
    };
    const cli_spec spec = {
        .name = "particles",
        .purpose = "Builds the initial particles of a case (and the walls of a lab case).",
        .about = "Lab cases: fills the case's [block:NAME] water blocks with fluid particles on "
                 "a lattice of spacing dx (hydrostatic initial pressure and density) and turns "
                 "its [wall:NAME] sections into boundary faces. Both files are written "
                 "atomically; on any error neither is changed.\n"
                 "Terrain studies (the case has [terrain]): fills the water bodies of the scene "
                 "(spate-extrude) from the terrain faces of the boundary (spate-perimeter, read, "
                 "not written) up to each body's level; only the particle file is written.",
        .args = CLI_CASE,
        .quiet_help = "no summary line (warnings and errors are still printed)",
        .opts = opts,
    };
    cli_args a;
    int rc = cli_parse(&spec, argc, argv, &a);
    if (rc != CLI_RUN) return rc;
    if (strcmp(ppath, bpath) == 0)
        return cli_usage_error(&spec, "--particles and --boundary name the same file '%s'", ppath);
    return run(a.case_path, ppath, bpath, spath);
}
