/* spate-qgis: options, then qgs_run() (see qgis.h).
 * Exit status: 0 written, 1 error (nothing written or changed), 2 bad usage. */
#include "../../common/cli.h"
#include "qgis.h"

int main(int argc, char **argv) {
    qgs_options o = {.maps = "maxfields", .output = "study.qgs"};
    const cli_opt opts[] = {
        {.name = "maps", .letter = 'm', .arg = "DIR", .kind = CLI_STRING, .dest = &o.maps,
         .help = "the maps of spate-maxfields (default maxfields)"},
        {.name = "damage", .letter = 'd', .arg = "FILE", .kind = CLI_STRING, .dest = &o.damage,
         .help = "the damage layers of spate-damage (damage/assets.gpkg; default none)"},
        {.name = "output", .letter = 'o', .arg = "FILE", .kind = CLI_STRING, .dest = &o.output,
         .help = "the QGIS project to write (default study.qgs)"},
        {.name = "title", .letter = 't', .arg = "TEXT", .kind = CLI_STRING, .dest = &o.title,
         .help = "the project's title (default the name of the project's folder)"},
        {0},
    };
    const cli_spec spec = {
        .name = "qgis",
        .purpose = "QGIS styles beside a study's flood maps and a QGIS project over them.",
        .about = "Writes DIR/NAME.qml beside each map of DIR it knows (QGIS 3.22 loads it as the "
                 "map's style when the map is opened by hand):\n"
                 "  colour ramps over the range of the map's statistics (GDAL): max_depth, "
                 "depth_<T> (blues, from 0), max_speed (yellow to red, from 0), max_q, q_<T>, "
                 "hazard_rating, wet_duration (from 0; a 0 is transparent in these: not "
                 "flooded), arrival_time, time_of_max_depth (red for the earliest to blue for "
                 "the latest), max_level;\n"
                 "  hazard_class: its classes with the colours and names of its own colour "
                 "table;\n"
                 "  terrain: QGIS's hillshade (a study without terrain.tif gets no hillshade, "
                 "with a warning).\n"
                 "Then the project FILE: the damage layers of --damage (styled by the "
                 "layer_styles table spate-damage writes into the GeoPackage) over the flood "
                 "maps (one shown at a time, max_depth first) over the hillshade, in the CRS "
                 "and extent of the maps, every file named by its path relative to the "
                 "project's folder. All files are written under tmp names and renamed into "
                 "place at the end: on any error none is created or changed.",
        .args = CLI_NO_CASE,
        .opts = opts,
    };
    cli_args a;
    int rc = cli_parse(&spec, argc, argv, &a);
    if (rc != CLI_RUN) return rc;
    return qgs_run(&o) == 0 ? CLI_EXIT_DONE : CLI_EXIT_ERROR;
}
