/* spate-perimeter: options, the terrain (scene.h5 or terrain.h5), then perimeter_build() and
 * perimeter_write() (see perimeter.h). Exit status: 0 written, 1 error (nothing written),
 * 2 bad usage. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../common/cli.h"
#include "../../common/log.h"
#include "../../common/scene.h"
#include "perimeter.h"

/* Writes the report to `path` through a tmp file renamed only once the boundary is written:
 * *tmp receives the tmp name. 0 or -1 after log_error. */
static int report_prepare(const char *path, const perim_report *rep, char *tmp, size_t cap) {
    snprintf(tmp, cap, "%s.tmp", path);
    FILE *f = fopen(tmp, "w");
    if (!f) {
        log_error("%s: cannot write the report: %s", tmp, strerror(errno));
        return -1;
    }
    perimeter_report_print(f, rep);
    if (fclose(f) != 0) {
        log_error("%s: cannot write the report: %s", tmp, strerror(errno));
        remove(tmp);
        return -1;
    }
    return 0;
}

/* Logs the report line by line (log_info: silent with --quiet). */
static void report_log(const perim_report *rep) {
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    if (!f) return;
    perimeter_report_print(f, rep);
    fclose(f);
    for (char *line = strtok(buf, "\n"); line; line = strtok(NULL, "\n")) log_info("%s", line);
    free(buf);
}

/* Loads the inputs, builds, writes. */
static int run(const char *case_path, const char *in_name, const char *in_path, const char *out,
               const char *report) {
    case_t *c = cli_case_load(case_path);
    if (!c) return -1;
    scene_t s;
    memset(&s, 0, sizeof s);
    int rc = -1, loaded = 0;
    if (strcmp(in_name, "scene") == 0) loaded = scene_read_file(in_path, &s) == 0;
    else loaded = ter_read_file(in_path, &s.t) == 0;
    if (!loaded) goto out;
    boundary_set b;
    perim_report rep;
    if (perimeter_build(c, &s.t, in_path, s.level, &b, &rep) < 0) goto out;
    char tmp[2048] = "";
    if (report && report_prepare(report, &rep, tmp, sizeof tmp) < 0) goto free_b;
    if (perimeter_write(out, c, &s.t, in_name, in_path, &b) < 0) {
        if (report) remove(tmp);
        goto free_b;
    }
    if (report && rename(tmp, report) != 0) {
        log_error("%s: cannot rename the report to %s: %s", tmp, report, strerror(errno));
        remove(tmp);
        goto free_b;
    }
    report_log(&rep);
    log_info("%zu vertices, %zu faces -> %s", b.nv, b.nf, out);
    rc = 0;
free_b:
    boundary_free(&b);
out:
    if (loaded) {
        if (strcmp(in_name, "scene") == 0) scene_free(&s);
        else ter_free(&s.t);
    }
    free(c);
    return rc;
}

int main(int argc, char **argv) {
    const char *scene = NULL, *terrain = NULL, *out = "boundary.h5", *report = NULL;
    const cli_opt opts[] = {
        {.name = "scene", .letter = 's', .arg = "FILE", .kind = CLI_STRING, .dest = &scene,
         .help = "scene file to read: corrected terrain and water levels (default scene.h5)"},
        {.name = "terrain", .letter = 't', .arg = "FILE", .kind = CLI_STRING, .dest = &terrain,
         .flags = CLI_OR_PREVIOUS, .help = "read a terrain file instead (no water levels)"},
        {.name = "output", .letter = 'o', .arg = "FILE", .kind = CLI_STRING, .dest = &out,
         .help = "boundary file to write (default boundary.h5)"},
        {.name = "report", .letter = 'r', .arg = "FILE", .kind = CLI_STRING, .dest = &report,
         .help = "also write the report (faces, repairs per mesh) to FILE"},
        {0},
    };
    const cli_spec spec = {
        .name = "perimeter",
        .purpose = "Builds the fixed frontiers of a georeferenced study as boundary faces.",
        .about = "The terrain surface (two triangles per quad of valid cell centres, merged "
                 "where planar with [perimeter] simplify), vertical walls along NODATA cells "
                 "(nodata = wall) and every [structure:NAME] mesh (read with Assimp, placed, "
                 "repaired and oriented outward). Coordinates are local (map minus the terrain's "
                 "origin). The boundary file is written atomically; on any error it is not "
                 "changed.",
        .args = CLI_CASE,
        .quiet_help = "no report on the terminal (warnings and errors are still printed)",
        .opts = opts,
    };
    cli_args a;
    int rc = cli_parse(&spec, argc, argv, &a);
    if (rc != CLI_RUN) return rc;
    const char *in = terrain ? terrain : scene ? scene : "scene.h5";
    if (strcmp(in, out) == 0 || (report && (strcmp(report, out) == 0 || strcmp(report, in) == 0)))
        return cli_usage_error(&spec, "the input, --output and --report must be different files");
    return run(a.case_path, terrain ? "terrain" : "scene", in, out, report) == 0 ? 0 : 1;
}
