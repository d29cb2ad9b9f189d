/* spate-damage: options, then dmg_run() (see damage.h).
 * Exit status: 0 written, 1 error (nothing written), 2 bad usage. */
#include <libgen.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include "../../common/cli.h"
#include "../../common/log.h"
#include "damage.h"

/* The default curves file: $SPATE_DATA/damage/jrc_europe.csv, else data/damage/jrc_europe.csv
 * beside the bin/ folder of this executable, else relative to the working folder. */
static void default_curves(char *buf, size_t cap) {
    const char *env = getenv("SPATE_DATA");
    if (env && *env) {
        snprintf(buf, cap, "%s/damage/jrc_europe.csv", env);
        return;
    }
    char exe[1024];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n > 0) {
        exe[n] = 0;
        char path[2048], *bin = dirname(exe);
        snprintf(path, sizeof path, "%s/../data/damage/jrc_europe.csv", bin);
        char *real = realpath(path, NULL); /* a plain name in the outputs when it exists */
        snprintf(buf, cap, "%s", real ? real : path);
        free(real);
        return;
    }
    snprintf(buf, cap, "data/damage/jrc_europe.csv");
}

/* Loads the case and assesses the damage: 0, or 1 after log_error. */
static int run(const char *case_path, const char *grids, const char *outdir) {
    case_t *c = cli_case_load(case_path);
    if (!c) return 1;
    char curves[2048];
    default_curves(curves, sizeof curves);
    int rc = dmg_run(c, grids, outdir, curves) == 0 ? 0 : 1;
    free(c);
    return rc;
}

int main(int argc, char **argv) {
    const char *grids = "run/grids.h5", *outdir = "damage";
    const cli_opt opts[] = {
        {.name = "grids", .letter = 'g', .arg = "FILE", .kind = CLI_STRING, .dest = &grids,
         .help = "flood grids (default run/grids.h5, from spate-solve)"},
        {.name = "outdir", .letter = 'o', .arg = "DIR", .kind = CLI_STRING, .dest = &outdir,
         .help = "output folder, created if needed (default damage)"},
        {0},
    };
    const cli_spec spec = {
        .name = "damage",
        .purpose = "Flood damage to the assets of the case's [damage] section, from a run's grids.",
        .about = "Substations (substations = FILE, polygons with a type HV/MV/LV or 1/2/3): "
                 "SPHERA's outage and damage model on the area-weighted mean depth over the grid "
                 "cells of each polygon at every time of the depth series (POS, EOS with the "
                 "restoration window, EOT, vulnerability, damage), and the same from max_depth "
                 "as a check.\n"
                 "Buildings or land use (buildings = FILE, polygons with a class): depth-damage "
                 "curves (curves = FILE, default data/damage/jrc_europe.csv next to the spate "
                 "installation, or $SPATE_DATA/damage/jrc_europe.csv) x maximum damage per m2 x "
                 "area.\n"
                 "Writes DIR/substations.csv, substations_summary.csv, buildings.csv, "
                 "assets.gpkg and summary.md, all at once: on any error none of them changes.",
        .args = CLI_CASE,
        .opts = opts,
    };
    cli_args a;
    int rc = cli_parse(&spec, argc, argv, &a);
    if (rc != CLI_RUN) return rc;
    return run(a.case_path, grids, outdir);
}
