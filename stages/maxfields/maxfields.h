/* maxfields: the flood fields of run/grids.h5 as GIS rasters (spate-maxfields).
 *
 * From the grids file (common/grids.h) it writes, into an output folder, Cloud-Optimized GeoTIFFs
 * (COG: DEFLATE, 256 x 256 tiles, overviews, statistics and every name in the file itself, no
 * .aux.xml) in the grid's CRS and geotransform: max_depth, max_q, max_speed, max_level,
 * arrival_time, time_of_max_depth, wet_duration, hazard_rating, hazard_class, terrain, and
 * depth_<t> / q_<t> at chosen times of the series; the depth and |q| series as NetCDF-CF
 * (series_depth.nc, series_q.nc: one band per series time); PNG quicklooks of max depth, max
 * speed, arrival time and hazard class. Cells where the water never was are nodata in the
 * continuous rasters (hazard_class keeps its class 0, dry). Every file is written under a tmp
 * name first and renamed into place only when all of them are written, so on an error no output
 * is half written or changed.
 *
 * Flood hazard rating for people (UK Defra/EA FD2320/TR2, 2006), per cell the maximum over the
 * series of HR = d (v + 0.5) + DF with v = |q| / d, i.e. HR = |q| + 0.5 d + DF(d) (see
 * mxf_hazard_cell for the samples that miss a peak); the debris
 * factor here depends on depth only: DF = 0 for d <= 0.25 m, 0.5 for 0.25 < d <= 0.75 m, 1 above.
 * Classes: low HR < 0.75, moderate < 1.25, significant < 2.0, extreme >= 2.0. */
#ifndef SPATE_MAXFIELDS_H
#define SPATE_MAXFIELDS_H

#include <stddef.h>
#include <stdint.h>

#define MXF_NODATA -9999.0         /* Float32 rasters */
#define MXF_CLASS_NODATA 255       /* hazard_class (Byte) */
#define MXF_OVERVIEW_MIN 16        /* cells: an overview level's largest side is at least this */
/* CF time units of the NetCDF series: the grids file has no calendar date, so t = 0 (the start
 * of the run) is put at the CF/Unix epoch */
#define MXF_SERIES_TIME_UNITS "seconds since 1970-01-01 00:00:00"

enum mxf_hazard {
    MXF_HZ_NONE = 0, MXF_HZ_LOW, MXF_HZ_MODERATE, MXF_HZ_SIGNIFICANT, MXF_HZ_EXTREME, MXF_HZ_N
};

typedef struct {
    const char *grids;        /* grids.h5 to read */
    const char *outdir;       /* folder to write (created when missing) */
    const double *times;      /* ntimes series times (s) for depth_<t> / q_<t> */
    size_t ntimes;
    int png;                  /* write the PNG quicklooks */
    int series;               /* write series_depth.nc, series_q.nc (if the file has a series) */
    double threshold;         /* wet depth (m) for statistics and classes; NaN = the file's */
    const char *time_unit;    /* "s", "min" or "h" for the time rasters */
} mxf_options;

/* Reads o->grids and writes every raster (see above) into o->outdir, with one summary log line
 * per raster. Returns 0, or -1 after log_error (missing or wrong grids file, a time outside the
 * series, a folder that cannot be written); then no output file was created or changed. */
int mxf_run(const mxf_options *o);

/* Debris factor DF(d) of FD2320 by depth d (m): 0, 0.5 or 1. */
double mxf_debris_factor(double d);
/* HR = |q| + 0.5 d + DF(d) for depth d (m) and unit discharge |q| (m2/s); 0 when d <= 0. */
double mxf_hazard_rating(double d, double q);
/* HR of one cell over the series (nt values d[k stride], qx, qy): the maximum of
 * mxf_hazard_rating over the samples, but at least the lower bounds that the running maxima give
 * between samples, max(qmax, 0.5 dmax + DF(dmax)) (then *raised = 1). Without a series (nt = 0)
 * the upper bound qmax + 0.5 dmax + DF(dmax). */
double mxf_hazard_cell(const float *d, const float *qx, const float *qy, size_t nt, size_t stride,
                       double dmax, double qmax, int *raised);
/* Class of a hazard rating (enum mxf_hazard); MXF_HZ_NONE when the cell is not wet. */
uint8_t mxf_hazard_class(double hr, int wet);
/* Class names, index = class ("dry", "low", ...). */
extern const char *const mxf_hazard_names[MXF_HZ_N];

/* Parses "T1,T2,..." (seconds, finite, >= 0) into a malloc'ed array. Returns 0, or -1 with a
 * message in err (capacity cap) naming the bad item. */
int mxf_parse_times(const char *s, double **t, size_t *n, char *err, size_t cap);

/* Number of overview levels (factors 2, 4, 8, ...) of an nx x ny raster's COG: every level whose
 * largest side (GDAL rounds a level's size up) is at least MXF_OVERVIEW_MIN cells; 0 when even
 * the first halving is smaller (a largest side of 30 cells or less). */
int mxf_overview_count(size_t nx, size_t ny);

/* Seconds per unit of a time-unit name ("s", "min", "h"); 0 for an unknown name. */
double mxf_time_unit(const char *name);

#endif
