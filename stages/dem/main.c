/* spate-dem: options, then cli_case_load(), dem_build() and ter_write_file() (see dem.h).
 * Exit status: 0 written, 1 error (nothing written), 2 bad usage. */
#include <stdio.h>
#include <stdlib.h>

#include "../../common/cli.h"
#include "../../common/h5f.h"
#include "../../common/log.h"
#include "dem.h"

/* The provenance lines: the DEM, the study area and the Manning map (if any) and the case file. */
static int inputs_of(const case_t *c, char *buf, size_t cap) {
    buf[0] = '\0';
    if (h5f_input_line(buf, cap, "dem", c->terrain.dem) < 0) return -1;
    if (c->terrain.study_area[0] &&
        h5f_input_line(buf, cap, "study_area", c->terrain.study_area) < 0)
        return -1;
    if (c->terrain.manning_map[0] &&
        h5f_input_line(buf, cap, "manning_map", c->terrain.manning_map) < 0)
        return -1;
    return h5f_input_line(buf, cap, "case", c->path);
}

static int run(const char *case_path, const char *out) {
    case_t *c = cli_case_load(case_path);
    if (!c) return 1;
    int rc = 1;
    ter_grid g;
    char inputs[4096];
    if (!c->terrain.line) {
        log_error("%s: no [terrain] section (spate-dem needs dem = FILE)", case_path);
        goto done;
    }
    if (dem_build(&c->terrain, case_path, &g) < 0) goto done;
    if (inputs_of(c, inputs, sizeof inputs) == 0 && ter_write_file(out, &g, inputs) == 0) {
        dem_summary(&g, out);
        rc = 0;
    }
    ter_free(&g);
done:
    free(c);
    return rc;
}

int main(int argc, char **argv) {
    const char *out = "terrain.h5";
    const cli_opt opts[] = {
        {.name = "output", .letter = 'o', .arg = "FILE", .kind = CLI_STRING, .dest = &out,
         .help = "terrain file to write (default terrain.h5)"},
        {0},
    };
    const cli_spec spec = {
        .name = "dem",
        .purpose = "Imports the DEM of a case as its terrain grid.",
        .about = "Reads the DEM of the case's [terrain] section (any GDAL raster), reprojects it "
                 "to a projected CRS (crs = auto: the DEM's own, or the UTM zone of a geographic "
                 "DEM), clips and resamples it to square cells, fills NODATA holes and writes "
                 "the terrain grid, with the bed's Manning n when manning_map names a raster or "
                 "polygons of it. The file is written atomically; on any error it is not "
                 "changed.",
        .args = CLI_CASE,
        .quiet_help = "no summary line (warnings and errors are still printed)",
        .opts = opts,
    };
    cli_args a;
    int rc = cli_parse(&spec, argc, argv, &a);
    if (rc != CLI_RUN) return rc;
    return run(a.case_path, out);
}
