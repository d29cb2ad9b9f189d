/* spate-damage: flood damage to assets from the flood grids of a run (run/grids.h5).
 *
 * Electrical substations (polygons with a type HV/MV/LV): SPHERA's outage and damage model
 * (Amicarelli et al., SPHERA electrical_substations.f90; docs/notes/sphera-chain.md) on the
 * area-weighted mean depth over the grid cells in each polygon, at each time of the depth series:
 *   Y(t) mean depth, Ymax running maximum, POS(Y) probability of an outage start, EOS(t) expected
 *   outage status within a restoration window, EOT expected outage time, Vu(Ymax) vulnerability
 *   (a 6th-degree fit of HAZUS-MH points), damage = Vu x value[type].
 * Buildings or land use (polygons with a class): depth-damage curves (JRC, Huizinga et al. 2017,
 * or a user file), damage = fraction(depth) x maximum damage per m2 x polygon area.
 *
 * Module prefix dmg_. Files: cells.c (cell weights of a polygon), substations.c (the substation
 * model), curves.c (the curves file), damage.c (the run), output.c (CSV, GPKG, summary), style.c
 * (the layers' QGIS style). */
#ifndef SPATE_STAGE_DAMAGE_H
#define SPATE_STAGE_DAMAGE_H

#include <stddef.h>

#include "../../common/case.h"
#include "../../common/grids.h"
#include "../../common/vector.h"

/* ---- cell weights (cells.c) */

#define DMG_SUBSAMPLE 16 /* sample lines per cell row for the fraction of a cell in a polygon */

typedef struct {
    size_t n;            /* cells with a part of the polygon */
    size_t *cell;        /* r * nx + c */
    double *w;           /* fraction of the cell's area inside the polygon, (0, 1] */
    double grid_area;    /* m2 of the polygon over the grid: sum of w x cell area */
    double area_tol;     /* m2, bound of the sampling error of grid_area: the rings' total
                          * east-west extent (sum of |dx| over edges) x cell height / (2N) */
} dmg_cells;

/* The cells of grid (nx, ny, gt: north-up GDAL geotransform) that polygon feature i of L
 * covers, each with the fraction of its area inside the polygon (holes excluded, parts of a
 * MultiPolygon united). The fraction is the mean over DMG_SUBSAMPLE horizontal lines through
 * the cell, at heights (k + 1/2)/N of the cell, of the length of the line inside the polygon
 * divided by the cell width: exact in x (from the rings' crossings of each line) and a midpoint
 * rule in y, so interior cells get 1 and a straight edge is exact. A polygon too thin to meet
 * any line gets the cell of a point on its surface, with weight area / cell area.
 * Returns 0 (out->n may be 0 when the polygon lies off the grid), or -1 after log_error (not a
 * polygon, out of memory). Free with dmg_cells_free. */
int dmg_cell_weights(const vec_layer *L, size_t i, size_t nx, size_t ny, const double gt[6],
                     dmg_cells *out);
void dmg_cells_free(dmg_cells *c);

/* Weighted mean of field[cell] over the cells (NaN values skipped); *wsum (if not NULL) gets
 * the sum of the weights used. NaN when no weight is left. */
double dmg_mean(const dmg_cells *c, const double *field, double *wsum);
double dmg_mean_f32(const dmg_cells *c, const float *field, double *wsum);
/* Largest field[cell] over the cells (NaN skipped; NaN when none). */
double dmg_max(const dmg_cells *c, const double *field);

/* ---- substation model (substations.c) */

enum dmg_sub_type { DMG_HV = 0, DMG_MV = 1, DMG_LV = 2 };
extern const char *const dmg_sub_type_names[3]; /* "HV", "MV", "LV" */

typedef struct {
    double pos_full;       /* m: POS = 1 at and above (default 0.52) */
    double pos_slope;      /* 1/m: POS = slope Y below pos_full (default 1.92) */
    double eos_threshold;  /* POS above which an outage starts (default 0.49) */
    double restoration_s;  /* restoration window (s), default 11 h */
    double value[3];       /* value of an HV, MV, LV substation (currency units) */
} dmg_sub_model;

/* The model's parameters from the case's [damage] section (defaults of case.c). */
void dmg_sub_model_from_case(const case_damage *d, dmg_sub_model *m);

/* The type of a substation from an attribute value: HV, MV, LV (any case, blanks trimmed) or
 * SPHERA's 1, 2, 3. Returns enum dmg_sub_type, or -1 for anything else. */
int dmg_sub_type(const char *s);

/* Probability of an outage start at mean depth y (m): 1 for y >= pos_full, pos_slope y for
 * 0 < y < pos_full, 0 when dry (y <= 0 or NaN). */
double dmg_pos(const dmg_sub_model *m, double y);

/* The 6th-degree vulnerability polynomial a y^6 + ... + f y of the notes (no clamping). */
double dmg_vu_poly(double y);
/* Vulnerability from the maximum depth: 0 when dry, 0.15 at ymax >= 10 m, else dmg_vu_poly. */
double dmg_vu(double ymax);

typedef struct {
    double ymax, t_ymax;   /* largest Y of the series and its time (t of the first maximum) */
    double vu, damage;     /* at the end of the series (from ymax) */
    double eot;            /* s, expected outage time at the end of the series */
    int outages;           /* number of periods with EOS = 1 */
    double out_from;       /* s, first time with EOS = 1 (NaN: never out) */
    double restored;       /* s, last time an outage starts (POS > threshold) + restoration
                            * window: EOS returns to 0 after it (NaN: never out) */
    int out_at_end;        /* EOS = 1 at the last time of the series */
} dmg_sub_result;

/* The substation model over a series of nt times t[] (s, increasing) and mean depths y[] (m):
 * ymax[k] running maximum, pos[k], eos[k] = 1 when some time t_i in [t_k - restoration, t_k]
 * has POS_i > eos_threshold (the sum of max(POS_i - threshold, 0) over the window is > 0;
 * the window, not SPHERA's latch), eot[k] = sum of dt_j over j <= k with eos[j] = 1, vu[k] =
 * dmg_vu(ymax[k]), damage[k] = vu[k] x value. dt_j = t_j - t_(j-1): each time stands for the
 * interval that ends at it, so a shorter last interval counts its own length; the first time
 * counts t_1 - t_0, the series interval (SPHERA counts dt_out_sub at every output time), and
 * nothing when nt = 1. Output arrays have nt elements (any may be NULL); *r gets the summary. */
void dmg_sub_series(const dmg_sub_model *m, double value, const double *t, const double *y,
                    size_t nt, double *ymax, double *pos, int *eos, double *eot, double *vu,
                    double *damage, dmg_sub_result *r);

/* ---- depth-damage curves (curves.c) */

typedef struct {
    char name[64];
    double max_m2;         /* maximum damage per m2 (currency units); NaN = not given */
    double *frac;          /* damage fraction at each depth of the table */
} dmg_curve;

typedef struct {
    char path[1024];
    char source[512], currency[64], price_year[32];
    size_t ndepth, nclass;
    double *depth;         /* m, ndepth, strictly increasing, >= 0 */
    dmg_curve *cls;        /* nclass */
} dmg_curves;

/* Reads a curves file (format in docs/file-formats.md, "spate-damage outputs", and
 * data/damage/jrc_europe.csv): '#' comment lines and blank lines anywhere; key lines
 * "source,...", "currency,...", "price_year,..."; the header "depth_m,CLASS,CLASS,..."; the row
 * "max_damage_m2,V,V,..." (NA = not given); then one row per depth "D,F,F,..." with depths
 * strictly increasing from >= 0 and fractions in [0, 1]. Errors name file:line and the cause.
 * 0 or -1. */
int dmg_curves_read(const char *path, dmg_curves *cv);
void dmg_curves_free(dmg_curves *cv);
/* Index of class `name` (case-insensitive, blanks trimmed), or -1. */
int dmg_curves_find(const dmg_curves *cv, const char *name);
/* "a, b, c": the class names, for messages. */
void dmg_curves_names(const dmg_curves *cv, char *buf, size_t cap);
/* Damage fraction of class k at depth d (m): linear between the table's points, the first
 * point's fraction below the first depth (0 when dry: d <= 0 or NaN), the last point's beyond
 * the last depth. */
double dmg_curve_eval(const dmg_curves *cv, int k, double d);

/* ---- the run (damage.c, output.c) */

typedef struct {
    char label[128];       /* name / id attribute, else #fid */
    int type;              /* enum dmg_sub_type */
    double value;          /* value[type] */
    double area;           /* m2, OGR_G_Area */
    size_t ncells;
    double *y, *ymax, *pos, *eot, *vu, *damage; /* nt each (series) */
    int *eos;
    dmg_sub_result r;
    double y_peak;         /* area-weighted mean of max_depth (a check on ymax) */
    double pos_peak, vu_peak, damage_peak;
} dmg_sub;

typedef struct {
    char label[128];
    char cls[64];          /* the class as found in the curves file */
    int k;                 /* its index */
    double area;           /* m2, OGR_G_Area */
    size_t ncells;
    double depth_mean;     /* m, area-weighted mean of max_depth */
    double depth_max;      /* m, largest max_depth over the cells */
    double frac;           /* damage fraction at depth_mean */
    double max_m2;         /* the class's maximum damage per m2 (NaN: not given) */
    double damage;         /* frac x max_m2 x area (NaN when max_m2 is not given) */
} dmg_bld;

typedef struct {
    const case_t *c;
    const char *grids_path;
    const grd_set *g;
    dmg_sub_model model;
    const char *sub_currency;
    vec_layer subs;        /* n = 0 without substations */
    dmg_sub *sub;
    vec_layer blds;        /* n = 0 without buildings */
    dmg_bld *bld;
    dmg_curves curves;
} dmg_study;

/* The whole stage: reads grids_path and the assets of c's [damage] section, computes, and
 * writes outdir/{substations.csv, substations_summary.csv, buildings.csv, assets.gpkg,
 * summary.md} (those that apply) atomically: every file is written as a tmp file first and all
 * are renamed only when every one is complete; on any error none of the outputs changes.
 * curves_default is the curves file used when the case names none. 0 or -1 after log_error. */
int dmg_run(const case_t *c, const char *grids_path, const char *outdir,
            const char *curves_default);

/* The substations and buildings of a study already read (vec layers, grid, curves): fills
 * st->sub / st->bld. 0 or -1 after log_error naming the file and the feature. */
int dmg_compute(dmg_study *st);
void dmg_study_free(dmg_study *st);

/* Output files (output.c): each writes `tmp` (the caller renames it). 0 or -1 after log_error. */
int dmg_write_sub_csv(const dmg_study *st, const char *tmp);
int dmg_write_sub_summary_csv(const dmg_study *st, const char *tmp);
int dmg_write_bld_csv(const dmg_study *st, const char *tmp);
int dmg_write_gpkg(const dmg_study *st, const char *tmp);
int dmg_write_summary_md(const dmg_study *st, const char *tmp);

/* The QGIS style of the substations (subs = 1) or buildings layer of assets.gpkg (style.c): its
 * polygons graduated by their damage, a class for no damage and one for an undefined damage, the
 * currency in the legend. A .qml document (malloc'ed), or NULL when out of memory. */
char *dmg_style_qml(const dmg_study *st, int subs);

#endif
