/* case: the study's INI case file (parsed with libinih), with a documented default for every key.
 *
 * Sections and keys are documented in docs/case-file.md. Repeated objects are named sections:
 *   [wall:tank]   a fixed frontier: 2D `polyline = x0 y0 x1 y1 ...` or `box = x0 y0 x1 y1`,
 *                 3D `box = x0 y0 z0 x1 y1 z1` or `face = x y z  x y z  x y z [x y z]` (planar, convex);
 *                 `open = top|none|...` (box sides left out), `slip = free|no`, `velocity = vx vy [vz]`.
 *   [block:water] a water block: `box = ...`, optional `level` (free-surface height for the
 *                 hydrostatic initial state, default the block top), `velocity = ...`.
 *   [inlet:up]    an inlet section (`section = ...`) with `discharge = FILE` or `velocity = v`;
 *   [outlet:down] an outlet section; both are read by spate-solve (stages/solve/inout.c).
 * case_load() fails (returns -1, after log_error) on a malformed line, an unknown section or key, a
 * value out of range or of the wrong type, naming file, line and key. */
#ifndef SPATE_CASE_H
#define SPATE_CASE_H

#include <stddef.h>

#include "kernel.h"

#define CASE_NAME_MAX 64
#define CASE_MAX_WALLS 64
#define CASE_MAX_BLOCKS 32
#define CASE_MAX_COORDS 256 /* numbers in one polyline/face list */

enum case_integrator { CASE_INT_LEAPFROG = 0, CASE_INT_EULER = 1, CASE_INT_HEUN = 2 };
enum case_eos { CASE_EOS_LINEAR = 0, CASE_EOS_TAIT = 1 };
/* the solver's boundary methods, in the order of its table (stages/solve/wall.c) */
enum case_boundary { CASE_BOUNDARY_SA = 0 };
enum case_wall_shape { CASE_WALL_POLYLINE = 0, CASE_WALL_BOX = 1, CASE_WALL_FACE = 2 };
enum case_slip { CASE_SLIP_FREE = 0, CASE_SLIP_NO = 1 };

/* bit flags of the box sides left open: x-, x+, y-, y+, z-, z+ ("top" = + of the vertical axis) */
enum case_open {
    CASE_OPEN_XMIN = 1, CASE_OPEN_XMAX = 2, CASE_OPEN_YMIN = 4,
    CASE_OPEN_YMAX = 8, CASE_OPEN_ZMIN = 16, CASE_OPEN_ZMAX = 32
};

typedef struct {
    char name[CASE_NAME_MAX];
    int line;                     /* line of the section header, for messages */
    int shape;                    /* enum case_wall_shape */
    int ncoords;                  /* numbers in coords (polyline: 2 per point; face: 3 per vertex) */
    double coords[CASE_MAX_COORDS];
    double box_lo[3], box_hi[3];  /* box shape: corners (m) */
    int open;                     /* enum case_open flags, box only; default top open */
    int slip;                     /* enum case_slip, default free */
    double velocity[3];           /* wall velocity (m/s), default 0 */
} case_wall;

typedef struct {
    char name[CASE_NAME_MAX];
    int line;
    double lo[3], hi[3];          /* box corners (m) */
    double level;                 /* free-surface height for hydrostatics (m), default hi[vertical] */
    double velocity[3];           /* initial velocity (m/s), default 0 */
} case_block;


/* ---- georeferenced studies. Paths are stored resolved: a relative path in the case
 * file is relative to the case file's folder. Map coordinates are in the terrain's (target) CRS. */
#define CASE_PATH_MAX 1024
#define CASE_MAX_WATER 16
#define CASE_MAX_REGIONS 16
#define CASE_MAX_DAMS 8
#define CASE_MAX_STRUCTURES 16

enum case_resample {
    CASE_RESAMPLE_AUTO = 0,   /* average when coarsening, bilinear otherwise */
    CASE_RESAMPLE_AVERAGE, CASE_RESAMPLE_BILINEAR, CASE_RESAMPLE_CUBIC, CASE_RESAMPLE_NEAREST
};
enum case_water_mode { CASE_WATER_LEVEL = 0, CASE_WATER_FLAT_LAKE = 1 };
enum case_bathymetry { CASE_BATHY_NONE = 0, CASE_BATHY_THALWEG = 1 };

typedef struct {              /* [terrain]: spate-dem */
    int line;                 /* line of [terrain]; 0 = the case has no terrain */
    char dem[CASE_PATH_MAX];  /* dem = FILE (required): any GDAL raster */
    char crs[256];            /* crs = auto (default) | EPSG:n | any OGRSpatialReference user input;
                               * auto: the DEM's CRS if projected, the UTM zone of the DEM's centre
                               * (WGS 84) if geographic */
    int has_clip;
    double clip[4];           /* clip = xmin ymin xmax ymax, target CRS (default: whole DEM) */
    double cell;              /* cell = size (m) of the output grid; 0 (default) = native */
    int resample;             /* resample = auto|average|bilinear|cubic|nearest */
    double fill_distance;     /* fill_distance = cells searched to fill NODATA holes (GDALFillNodata),
                               * default 4; 0 = no filling */
    char study_area[CASE_PATH_MAX]; /* study_area = FILE (OGR polygon); "" = the whole grid */
    char manning_map[CASE_PATH_MAX]; /* manning_map = FILE: Manning n, a GDAL raster or OGR
                               * polygons; "" = none ([fluid] manning everywhere) */
    char manning_attribute[64]; /* manning_attribute = NAME: the polygons' n, default "manning" */
    int has_origin;
    double origin[3];         /* origin = x y z local origin (map); default lower-left grid corner, z 0 */
} case_terrain;

typedef struct {              /* [water:NAME]: spate-extrude; one water body per polygon feature */
    char name[CASE_NAME_MAX];
    int line;
    char polygons[CASE_PATH_MAX];  /* polygons = FILE (required; GeoJSON, GPKG, Shapefile) */
    char level_attribute[64];      /* level_attribute = NAME, default "level" */
    int has_level;
    double level;                  /* level = z: water-surface elevation (m), overrides the attribute */
    int mode;                      /* mode = level (default) | flat_lake */
    double lake_eps;               /* lake_eps = m: |z - z_surface| of lake cells (flat_lake), default 0.05 */
    int bathymetry;                /* bathymetry = none (default) | thalweg */
    int has_thalweg;
    double thalweg[4];             /* thalweg = x0 y0 x1 y1: dam toe to the most upstream lake point */
    double volume;                 /* volume = m3: correct the reconstructed bathymetry to it; 0 = off */
} case_water;

typedef struct {              /* [region:NAME]: dig/fill, cells inside get z */
    char name[CASE_NAME_MAX];
    int line;
    char polygons[CASE_PATH_MAX];
    double z;                 /* z = elevation (m) (required) */
} case_region;

typedef struct {              /* [dam:NAME]: polygons (or lines buffered by width), dry at t = 0 */
    char name[CASE_NAME_MAX];
    int line;
    char polygons[CASE_PATH_MAX];
    double width;             /* width = m for line features; default 0 = two grid cells */
} case_dam;

typedef struct {              /* [structure:NAME]: spate-perimeter, a mesh read with Assimp */
    char name[CASE_NAME_MAX];
    int line;
    char mesh[CASE_PATH_MAX]; /* mesh = FILE (required; PLY, STL, OBJ, ...) */
    double position[3];       /* position = x y z (map) of the mesh origin, default 0 0 0 */
    double rotation;          /* rotation = degrees about the vertical axis, counter-clockwise */
    double scale;             /* scale = factor, default 1 */
    int slip;                 /* slip = free (default) | no */
} case_structure;

typedef struct {              /* [perimeter]: spate-perimeter */
    int line;
    double simplify;          /* simplify = m: merge terrain cells where the terrain is planar to
                               * within this height; 0 (default) = two triangles per cell */
    int nodata_walls;         /* nodata = wall (default: vertical walls along NODATA cells) | outflow */
    double wall_height;       /* wall_height = m above the highest terrain/water, default 10 dx */
    int slip;                 /* slip = free (default) | no, for the terrain */
} case_perimeter;


/* ---- open boundaries (spate-solve): inlets that add particles, outlets that remove them */
#define CASE_MAX_INLETS 8
#define CASE_MAX_OUTLETS 8

typedef struct {              /* [inlet:NAME]: water enters through a section */
    char name[CASE_NAME_MAX];
    int line;
    int ncoords;
    double coords[CASE_MAX_COORDS]; /* section = 2D: x0 y0 x1 y1 (a segment); 3D: x y z of each
                                     * vertex of a planar convex polygon, in order */
    int law;                        /* enum case_inlet_law: which of discharge or velocity */
    char discharge[CASE_PATH_MAX];  /* discharge = FILE: hydrograph CSV t (s), Q (m3/s; m2/s in 2D) */
    double velocity;                /* velocity = m/s: constant speed through the section */
    int has_level;
    double level;                   /* level = m: water level at the section (hydrostatic
                                     * pressure; lattice points above it stay dry); default the
                                     * section's top */
    double direction[3];            /* direction = vector: the side the water goes to; default 0:
                                     * towards the middle of the domain box */
} case_inlet;

enum case_inlet_law { CASE_INLET_DISCHARGE = 1, CASE_INLET_VELOCITY = 2 };

typedef struct {              /* [outlet:NAME]: particles crossing a section leave the domain */
    char name[CASE_NAME_MAX];
    int line;
    int ncoords;
    double coords[CASE_MAX_COORDS]; /* section, as an inlet's */
    double direction[3];            /* the outside; default 0: away from the domain box's middle */
    int has_level;
    double level;                   /* level = m: a fixed-level outlet (a buffer past the section
                                     * holds the hydrostatic pressure of this level); default
                                     * none: a free outflow */
} case_outlet;


/* ---- flood outputs and damage */
#define CASE_MAX_SECTIONS 16

typedef struct {              /* [outputs]: flood grids, hydrographs, monitors (spate-solve) */
    int line;
    double grid_cell;         /* grid_cell = m: cell of run/grids.h5, a whole multiple of the
                               * terrain cell (rounded); 0 (default) = the terrain cell */
    double grid_interval;     /* grid_interval = s: time series of depth and q; default output_interval */
    double threshold;         /* threshold = m: depth that counts as wet (arrival), default 0.05 */
    int spray_filter;         /* spray_filter = yes|no (default no): SPHERA's compact-column filter */
    double min_particles;     /* min_particles = n: a column with fewer particles counts as dry
                               * (filters single particles running ahead); default 1 */
    double monitor_interval;  /* monitor_interval = s: hydrographs and monitors; default
                               * output_interval / 10 */
    char points[CASE_PATH_MAX];   /* points = FILE: monitor points (p, v, free surface) */
    char lines[CASE_PATH_MAX];    /* lines = FILE: monitor lines, sampled every dx */
} case_outputs;

typedef struct {              /* [section:NAME]: a flow-rate section, the vertical surface over
                               * the plan lines of a vector file; every crossing counted, signed
                               * (positive to the left of the line's direction) */
    char name[CASE_NAME_MAX];
    int line;
    char lines[CASE_PATH_MAX];    /* lines = FILE (required) */
} case_section;

typedef struct {              /* [damage]: spate-damage */
    int line;
    char substations[CASE_PATH_MAX]; /* substations = FILE: polygons with a type HV/MV/LV */
    char type_attribute[64];         /* type_attribute = NAME, default "type" */
    double value[3];                 /* value_hv, value_mv, value_lv: default 41000 16400 8200 */
    char currency[64];               /* currency = text, default "EUR-2018 (HAZUS-MH via SPHERA)" */
    double pos_full;                 /* pos_full = m: POS = 1 at and above, default 0.52 */
    double pos_slope;                /* pos_slope = 1/m: POS = slope Y below, default 1.92 */
    double eos_threshold;            /* eos_threshold: POS above which an outage starts, 0.49 */
    double restoration_h;            /* restoration_h = h: restoration window, default 11 */
    char buildings[CASE_PATH_MAX];   /* buildings = FILE: polygons with a class */
    char class_attribute[64];        /* class_attribute = NAME, default "class" */
    char curves[CASE_PATH_MAX];      /* curves = FILE (CSV), default data/damage/jrc_europe.csv */
} case_damage;

typedef struct {
    char path[1024];              /* the case file itself */
    /* [domain] */
    int dim;                      /* 2 or 3 (required) */
    double dx;                    /* particle spacing (m) (required, > 0) */
    double h_over_dx;             /* default 1.3, range [1, 3] */
    int periodic[3];              /* axis periodic? from periodic_x/_y/_z = lo hi */
    double periodic_lo[3], periodic_hi[3];
    int has_box;                  /* domain box given explicitly */
    double box_lo[3], box_hi[3];  /* domain box (m): particles leaving it stop the run */
    /* [fluid] */
    double rho0;                  /* default 1000 kg/m3 */
    double nu;                    /* laminar kinematic viscosity (m2/s), default 0 (off) */
    double c0;                    /* sound speed (m/s); 0 = auto: 10 sqrt(2 g H) (default) */
    int eos;                      /* enum case_eos, default linear (eq. 2.8) */
    double gravity[3];            /* default (0,-9.81) in 2D, (0,0,-9.81) in 3D */
    double body_force[3];         /* extra acceleration (m/s2), default 0 */
    double wall_drag;             /* quadratic drag coefficient of the frontiers, default 0 (off) */
    double wall_reaction;         /* factor of the elastic wall reaction (SPHERA), default 1 */
    double manning;               /* Manning n of the bed (s m^-1/3), default 0 (off) */
    /* [numerics] */
    int kernel;                   /* enum kern_type (kernel.h), in its order: cubic (default), wendland */
    int integrator;               /* enum case_integrator, default leapfrog */
    int boundary;                 /* enum case_boundary: the solver's boundary method, default sa */
    double cfl;                   /* default 0.2 (0.25 on a terrain), (0, 2] */
    double cv;                    /* viscous dt coefficient of eq. 5.2, default 0.05 */
    double alpha;                 /* Monaghan artificial viscosity, default 0.02 (0.1 on a terrain) */
    double theta_p, theta_u;      /* partial smoothing of pressure / velocity, default 0.2 / 0.2
                                     (0.25 / 0 on a terrain), [0,1] */
    double delta;                 /* delta-SPH density diffusion (Fourtakas), default 0 (off) */
    double rho_min, rho_max;      /* instability band as fractions of rho0, default 0.8 / 1.2 */
    double dt_min;                /* dt floor (s), default 1e-9 */
    double boundary_refresh;      /* reuse ray-swept SA terms until a move of this * dx; default 0
                                     (0.1 on a terrain) */
    int boundary_rays;            /* rays of the SA sweep: 2D count, 3D Gauss nodes; 0 = default */
    char numerics_note[160];      /* the keys a terrain study's defaults set ("cfl 0.25, ..."), or "" */
    /* [run] */
    double t_end;                 /* simulated end time (s) (required, > 0) */
    double output_interval;       /* snapshot interval (s), default t_end / 20 */
    double checkpoint_interval;   /* simulated time between checkpoints (s), default output_interval */
    int snapshot_deflate;         /* zlib level of snapshots and checkpoints, default 0 (none) */
    double flow_interval;         /* rows of run/flow.csv (inlets, outlets), default output_interval / 10 */
    int outflow;                  /* [domain] outflow = yes|no: particles leaving the domain box are
                                   * removed and counted instead of stopping the run; default yes
                                   * when the case has [terrain], no otherwise */
    /* objects */
    int nwalls;
    case_wall walls[CASE_MAX_WALLS];
    int nblocks;
    case_block blocks[CASE_MAX_BLOCKS];
    /* georeferenced studies */
    double water_column;          /* deepest water column (m) known from outside the case file: the
                                   * scene's water bodies (set by spate-particles, and by the solver
                                   * from the particle file's water_column attribute); 0 = none */
    case_terrain terrain;
    case_perimeter perimeter;
    int nwater, nregions, ndams, nstructures;
    case_water water[CASE_MAX_WATER];
    case_region regions[CASE_MAX_REGIONS];
    case_dam dams[CASE_MAX_DAMS];
    case_structure structures[CASE_MAX_STRUCTURES];
    /* flood outputs and damage */
    case_outputs outputs;
    case_damage damage;
    int nsections;
    case_section sections[CASE_MAX_SECTIONS];
    /* open boundaries */
    int ninlets, noutlets;
    case_inlet inlets[CASE_MAX_INLETS];
    case_outlet outlets[CASE_MAX_OUTLETS];
} case_t;

/* Loads and validates `path` into *c (defaults filled first). Returns 0, or -1 after log_error()
 * naming the file, the line and the key. */
int case_load(const char *path, case_t *c);

/* Fills *c with every default (dim 0 = unset). Defaults that depend on the dimension (gravity) are
 * left zero until it is known: case_load() sets them, or call case_set_dim(). */
void case_defaults(case_t *c);

/* Sets c->dim (2 or 3) and the dimension-dependent defaults: gravity (0,-9.81,0) in 2D,
 * (0,0,-9.81) in 3D. For cases built in code after case_defaults(); case_load() does it itself. */
void case_set_dim(case_t *c, int dim);

/* The sound speed of the weakly compressible fluid (m/s): c->c0 when it is set (> 0); otherwise
 * ("auto") 10 sqrt(2 |g| Hmax), with |g| the norm of c->gravity and Hmax the largest height of a
 * water column, max over blocks of (level - lo[vertical]) and c->water_column (negative heights count as 0), so that
 * the Mach number of the fastest free-fall flow stays near 0.1. When that is 0 (no gravity or no
 * water column) or smaller than 10 times the largest initial speed (block velocities, and wall
 * velocities, e.g. a moving lid), it is 10 max|velocity|. When every term is 0 it returns -1 after
 * log_error("<file>: [fluid] c0: cannot be 'auto' without gravity or flow; set it"). */
double case_sound_speed(const case_t *c);

/* One row of the key tables the parser is driven by, as docs/case-file.md states it. */
typedef struct {
    const char *section;   /* "domain", "wall", ...: the header without ":NAME" */
    int named;             /* 1: a repeated [section:NAME] */
    const char *key;
    const char *type;      /* "number", "integer", "word", "vector", "box", "file", ... */
    const char *def;       /* the default: a value, "required", or how it is found when not given
                            * ("t_end / 20"); "" when there is none */
    char range[96];        /* the accepted values ("> 0", "[0, 1]", "linear or tait", "lo < hi,
                            * 3D only"); "" when the type is all it takes */
    const char *meaning;   /* one line */
} case_key_info;

/* Fills *info with row i (from 0) of the key tables: sections in the order of the "unknown
 * section" message, keys in table order. Returns 0, or -1 when i is past the last row. */
int case_key_info_at(int i, case_key_info *info);

/* Index of the vertical axis (1 in 2D, 2 in 3D). */
static inline int case_vertical(const case_t *c) { return c->dim - 1; }

#endif
