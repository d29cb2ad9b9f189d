/* spate-maxfields: options, then mxf_run() (see maxfields.h).
 * Exit status: 0 written, 1 error (nothing written or changed), 2 bad usage. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "../../common/cli.h"
#include "../../common/log.h"
#include "maxfields.h"

/* The --times series: malloc'ed by mxf_parse_times, the last --times wins. */
typedef struct {
    double *t;
    size_t n;
} times_arg;

/* cli callback of --times: parses "T1,T2,..." into the times_arg dest. 0, or -1 with err. */
static int parse_times(const char *arg, void *dest, char *err, size_t cap) {
    times_arg *ts = dest;
    free(ts->t);
    return mxf_parse_times(arg, &ts->t, &ts->n, err, cap);
}

static const char *const time_units[] = {"s", "min", "h", NULL};

int main(int argc, char **argv) {
    mxf_options o = {.grids = "run/grids.h5", .outdir = "maxfields", .png = 1, .series = 1,
                     .threshold = NAN, .time_unit = "s"};
    times_arg times = {0};
    int no_png = 0, no_series = 0;
    const cli_opt opts[] = {
        {.name = "grids", .letter = 'g', .arg = "FILE", .kind = CLI_STRING, .dest = &o.grids,
         .help = "grids file (default run/grids.h5)"},
        {.name = "outdir", .letter = 'o', .arg = "DIR", .kind = CLI_STRING, .dest = &o.outdir,
         .help = "output folder, created when missing (default maxfields)"},
        {.name = "times", .letter = 't', .arg = "T1,T2,...", .kind = CLI_CALL, .dest = &times,
         .call = parse_times, .help = "times (s) of depth_<T>.tif and q_<T>.tif"},
        {.name = "no-png", .letter = 'n', .kind = CLI_FLAG, .dest = &no_png,
         .help = "no PNG quicklooks"},
        {.name = "no-series", .letter = 's', .kind = CLI_FLAG, .dest = &no_series,
         .help = "no series_depth.nc, series_q.nc (each holds nt x nx x ny float32 values "
                 "before compression); older ones are removed"},
        {.name = "threshold", .letter = 'd', .arg = "M", .kind = CLI_POSITIVE, .dest = &o.threshold,
         .expect = "a depth > 0 (m)",
         .help = "depth (m) that counts as wet in the statistics, the hazard classes and the "
                 "quicklooks (default: the file's threshold)"},
        {.name = "time-unit", .letter = 'u', .arg = "s|min|h", .kind = CLI_CHOICE,
         .dest = &o.time_unit, .choices = time_units,
         .help = "unit of the time rasters: s (default), min or h"},
        {0},
    };
    const cli_spec spec = {
        .name = "maxfields",
        .purpose = "Flood maps from the grids of a run (run/grids.h5, written by spate-solve).",
        .about = "Cloud-Optimized GeoTIFFs (Float32, DEFLATE, 256 x 256 tiles, overviews, "
                 "statistics, nodata -9999) in the grid's CRS and geotransform:\n"
                 "  max_depth (m), max_q (m2/s), max_speed (m/s), max_level (m), hazard_rating "
                 "HR = d (v + 0.5) + DF (UK FD2320: DF = 0 for d <= 0.25 m, 0.5 for d <= 0.75 m, "
                 "1 above; the maximum over the time series), all nodata where the water never "
                 "was; arrival_time, time_of_max_depth, wet_duration (nodata where the depth "
                 "never reached the threshold); hazard_class (Byte with a colour table and the "
                 "class names as CLASS_<k> metadata: 0 dry, 1 low < 0.75, 2 moderate < 1.25, 3 "
                 "significant < 2, 4 extreme; 255 = no terrain); terrain (m); and depth_<T>, "
                 "q_<T> at each --times value (nearest series time; nodata where dry then);\n"
                 "NetCDF-CF series_depth.nc and series_q.nc (one band per series time, CF time "
                 "axis in seconds since the start of the run, put at 1970-01-01);\n"
                 "PNG quicklooks of max depth, max speed, arrival time and hazard class. All "
                 "files are written under tmp names and renamed into place at the end: on any "
                 "error no output is created or changed.",
        .args = CLI_NO_CASE,
        .opts = opts,
    };
    cli_args a;
    int rc = cli_parse(&spec, argc, argv, &a);
    if (rc == CLI_RUN) {
        o.png = !no_png;
        o.series = !no_series;
        o.times = times.t;
        o.ntimes = times.n;
        rc = mxf_run(&o) == 0 ? CLI_EXIT_DONE : CLI_EXIT_ERROR;
    }
    free(times.t);
    return rc;
}
