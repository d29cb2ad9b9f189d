/* quicklook: PNG previews of a flood raster for spate-maxfields, in two forms:
 *  - the map: one pixel per cell, the field in a colour scale over a grey hillshade of the terrain
 *    (dry and not reached cells show the hillshade alone; cells without terrain are transparent),
 *    georeferenced: a world file and the CRS in GDAL's .aux.xml, so QGIS puts it on the map;
 *  - the framed quicklook: that map scaled to fit 800 x 600 px, with a title, a legend (unit,
 *    min/max, dry and no-terrain swatches, or the class names) and a scale bar; not
 *    georeferenced (the frame and legend share the picture).
 * The hillshade and the colours are GDAL's DEM processing (gdaldem hillshade and color-relief on
 * in-memory rasters), the frame and its text are drawn with cairo, and both PNGs are written
 * through GDAL's PNG driver. */
#ifndef SPATE_MXF_QUICKLOOK_H
#define SPATE_MXF_QUICKLOOK_H

#include <stddef.h>
#include <stdint.h>

enum mxf_ramp {
    MXF_RAMP_DEPTH = 0, /* light to dark blue */
    MXF_RAMP_SPEED,     /* yellow, orange, red */
    MXF_RAMP_TIME,      /* red (early) through yellow to blue (late) */
    MXF_NRAMPS
};

typedef struct {
    const char *title;        /* "Maximum depth" */
    const char *unit;         /* "m" ("" for classes) */
    size_t nx, ny;
    const double *gt;         /* the grid's GDAL geotransform (6 values; projected, metres) */
    const char *crs_wkt;      /* the grid's CRS as WKT, or "" / NULL for none */
    const double *terrain;    /* ny * nx elevations, NaN = no terrain (hillshade background) */
    const float *v;           /* ny * nx values of a continuous field, or NULL */
    const uint8_t *mask;      /* ny * nx: 1 where v is drawn (wet / reached cells) */
    int ramp;                 /* enum mxf_ramp */
    double vmin, vmax;        /* colour scale range (widened here when equal) */
    const uint8_t *cls;       /* ny * nx class values instead of v (0 = not drawn), or NULL */
    int nclass;               /* classes 1..nclass-1 are drawn and listed (0 = dry) */
    const char *const *class_names;
    const uint8_t (*class_rgb)[3];
} mxf_look;

/* Renders the look and writes three files, each at the exact path given (the caller renames them
 * into place): `png` the framed quicklook (RGB), `map_png` the map alone (RGBA, one pixel per
 * cell, with its CRS and geotransform in the side-car <map_png>.aux.xml that GDAL writes) and
 * `map_world` the map's world file. Returns 0, or -1 after log_error naming the file; files
 * written before the error are left for the caller to remove. */
int mxf_look_write(const char *png, const char *map_png, const char *map_world, const mxf_look *l);

#endif
