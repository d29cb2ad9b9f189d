/* case: the INI case file, parsed with libinih. See case.h and docs/case-file.md.
 *
 * How the parse works:
 * - Every section is described by one key table (key_row): each row names a key, its type, where
 *   its value goes in the section's struct (offsetof), its range, its default as the docs state
 *   it, and a one-line meaning. One parser serves all the tables; a new key is one row. The rows
 *   are also the source of the docs check (case_key_info_at, tests/unit/test_case_docs.c).
 * - A "preset" default is the text of the row, parsed by the key's own parser when the section is
 *   reset, so the default the docs state is the value the code uses. Other defaults are zero, or
 *   derived once the whole file is read (the per-section check functions).
 * - A custom line reader feeds ini_parse_stream(), so the current line number is known in the
 *   handler (the Debian libinih is built without INI_HANDLER_LINENO), section headers are seen
 *   even for empty sections (unknown/duplicate sections are errors at their line), overlong lines
 *   are an error instead of being split silently, and indented "key = value" lines are handed to
 *   inih de-indented (inih would read them as a continuation of the previous key).
 * - Only coordinate lists (polyline, face) may continue over indented lines.
 * - The first error stops the parse; it is kept and printed once, so the message always names the
 *   earliest bad line (a malformed line found by inih, whose line number ini_parse returns, or a
 *   key the handler rejected).
 * - Values whose valid count depends on dim (box, gravity, velocity, ...) are stored raw with
 *   their line and checked once the whole file is read. */
#include "case.h"

#include <ctype.h>
#include <errno.h>
#include <ini.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/types.h>

#include "log.h"

/* ---------------------------------------------------------------- key tables: the types */

enum key_type {
    KT_NUMBER,      /* double in [lo, hi] */
    KT_NUMBER_AUTO, /* double in [lo, hi], or 'auto' = 0 */
    KT_INTEGER,     /* int: a whole number in [lo, hi] */
    KT_DIM,         /* int: exactly 2 or 3 */
    KT_WORD,        /* int: the index of the value among `words` ("a|b|c") */
    KT_YESNO,       /* int: no = 0, yes = 1 */
    KT_VECTOR,      /* double[3]: dim numbers, checked once dim is known */
    KT_BOX,         /* double lo[3] at off, hi[3] at aux_off: 2 dim numbers, lo first */
    KT_LIST,        /* double[n]: exactly n numbers */
    KT_COORDS,      /* double[CASE_MAX_COORDS] at off, their count (int) at aux_off; continues */
    KT_PERIODIC,    /* double lo at off, hi at aux_off: "lo hi" with hi > lo */
    KT_SIDES,       /* int: enum case_open flags; 'top' (OPEN_TOP) resolved once dim is known */
    KT_PATH,        /* char[CASE_PATH_MAX]: relative to the case file's folder */
    KT_STRING,      /* char[n] */
    KT_NTYPES
};

enum key_default {
    DEF_PRESET,   /* `def` is a value: parsed into the field whenever the section is reset */
    DEF_ZERO,     /* the field stays zero or empty; `def` says what that means */
    DEF_DERIVED,  /* computed from other keys when not given (here, or by a stage); `def` says how */
    DEF_REQUIRED  /* the key must be given; `def` is "required" */
};

typedef struct {
    const char *name;
    int type;            /* enum key_type */
    size_t off;          /* the value in the section's struct */
    size_t aux_off;      /* box and periodic: the hi value; coords: the count */
    int has_flag;        /* when the key is given, the int at flag_off is set to flag_val */
    size_t flag_off;
    int flag_val;
    int n;               /* list: numbers expected; string: capacity */
    double lo, hi;       /* number and integer range; -INFINITY/INFINITY = unbounded */
    int lo_open, hi_open;
    const char *words;   /* word: the keywords, '|'-separated; the value is the index */
    int only_dim;        /* 2 or 3: the key is valid only in that dimension; 0 = in both */
    int group;           /* keys of one nonzero group exclude each other (a wall's shape) */
    int def_kind;        /* enum key_default */
    const char *def;     /* the default as docs/case-file.md states it */
    const char *meaning; /* one line */
} key_row;

#define KEY(k, t) .name = (k), .type = (t)
#define AT(st, field) .off = offsetof(st, field)
#define AUX(st, field) .aux_off = offsetof(st, field)
#define FLAG(st, field, val) .has_flag = 1, .flag_off = offsetof(st, field), .flag_val = (val)
#define ANY .lo = -INFINITY, .hi = INFINITY
#define GE(v) .lo = (v), .hi = INFINITY
#define GT(v) .lo = (v), .hi = INFINITY, .lo_open = 1
#define IN(a, b) .lo = (a), .hi = (b)
#define PRESET(text) .def_kind = DEF_PRESET, .def = (text)
#define ZERO(text) .def_kind = DEF_ZERO, .def = (text)
#define DERIVED(text) .def_kind = DEF_DERIVED, .def = (text)
#define REQUIRED .def_kind = DEF_REQUIRED, .def = "required"
#define MEANS(text) .meaning = (text)

enum { OPEN_TOP = 64 }; /* "top" before dim is known */
static const char *const side_names[] = {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax", "top", "none"};
static const int side_bits[] = {CASE_OPEN_XMIN, CASE_OPEN_XMAX, CASE_OPEN_YMIN, CASE_OPEN_YMAX,
                                CASE_OPEN_ZMIN, CASE_OPEN_ZMAX, OPEN_TOP, 0};
#define NSIDES ((int)(sizeof side_names / sizeof side_names[0]))

/* ---------------------------------------------------------------- key tables: the rows */

static const key_row domain_keys[] = {
    {KEY("dim", KT_DIM), AT(case_t, dim), REQUIRED, MEANS("number of space dimensions")},
    {KEY("dx", KT_NUMBER), AT(case_t, dx), GT(0), REQUIRED,
     MEANS("particle spacing of the initial lattice (m)")},
    {KEY("h_over_dx", KT_NUMBER), AT(case_t, h_over_dx), IN(1, 3), PRESET("1.3"),
     MEANS("smoothing length h = h_over_dx * dx")},
    {KEY("periodic_x", KT_PERIODIC), AT(case_t, periodic_lo[0]), AUX(case_t, periodic_hi[0]),
     FLAG(case_t, periodic[0], 1), ZERO("not periodic"),
     MEANS("x is periodic with period hi - lo (m); particles leaving at hi enter at lo")},
    {KEY("periodic_y", KT_PERIODIC), AT(case_t, periodic_lo[1]), AUX(case_t, periodic_hi[1]),
     FLAG(case_t, periodic[1], 1), ZERO("not periodic"), MEANS("same for y")},
    {KEY("periodic_z", KT_PERIODIC), AT(case_t, periodic_lo[2]), AUX(case_t, periodic_hi[2]),
     FLAG(case_t, periodic[2], 1), .only_dim = 3, ZERO("not periodic"), MEANS("same for z")},
    {KEY("box", KT_BOX), AT(case_t, box_lo), AUX(case_t, box_hi), FLAG(case_t, has_box, 1),
     DERIVED("the bounding box of the walls and the water, grown"),
     MEANS("the domain box (m): a particle leaving it stops the run, or leaves by the outflow")},
    {KEY("outflow", KT_YESNO), AT(case_t, outflow), DERIVED("yes with a [terrain], else no"),
     MEANS("particles leaving the domain box are removed and counted instead of stopping the run")},
};

static const key_row fluid_keys[] = {
    {KEY("rho0", KT_NUMBER), AT(case_t, rho0), GT(0), PRESET("1000"),
     MEANS("reference density (kg/m3)")},
    {KEY("nu", KT_NUMBER), AT(case_t, nu), GE(0), PRESET("0"),
     MEANS("laminar kinematic viscosity (m2/s, Morris); 0 = off, water is 1e-6")},
    {KEY("c0", KT_NUMBER_AUTO), AT(case_t, c0), GE(0), PRESET("auto"),
     MEANS("sound speed of the weakly compressible fluid (m/s); 0 = auto")},
    {KEY("eos", KT_WORD), AT(case_t, eos), .words = "linear|tait", PRESET("linear"),
     MEANS("equation of state: linear (eq. 2.8) or Tait")},
    {KEY("gravity", KT_VECTOR), AT(case_t, gravity),
     DERIVED("(0, -9.81) in 2D, (0, 0, -9.81) in 3D"), MEANS("gravity acceleration (m/s2)")},
    {KEY("body_force", KT_VECTOR), AT(case_t, body_force), ZERO("0"),
     MEANS("extra uniform acceleration (m/s2)")},
    {KEY("wall_drag", KT_NUMBER), AT(case_t, wall_drag), IN(0, 1), PRESET("0"),
     MEANS("quadratic drag coefficient C_f of every frontier: tau = rho C_f |u_t| u_t; 0 = off")},
    {KEY("manning", KT_NUMBER), AT(case_t, manning), IN(0, 0.5), PRESET("0"),
     MEANS("Manning roughness n of the bed (s m^-1/3): tau = rho g n^2 |U| U / d^(1/3); 0 = off")},
};

static const key_row numerics_keys[] = {
    {KEY("kernel", KT_WORD), AT(case_t, kernel), .words = "cubic|wendland", PRESET("cubic"),
     MEANS("smoothing kernel: cubic B-spline or Wendland C2")},
    {KEY("integrator", KT_WORD), AT(case_t, integrator), .words = "leapfrog|euler|heun",
     PRESET("leapfrog"), MEANS("time integration scheme")},
    {KEY("boundary", KT_WORD), AT(case_t, boundary), .words = "sa", PRESET("sa"),
     MEANS("boundary method of the walls and the terrain")},
    {KEY("cfl", KT_NUMBER), AT(case_t, cfl), IN(0, 2), .lo_open = 1,
     DERIVED("0.25 with a [terrain], else 0.2"),
     MEANS("CFL coefficient of the time step (eq. 5.2)")},
    {KEY("cv", KT_NUMBER), AT(case_t, cv), IN(0, 1), .lo_open = 1, PRESET("0.05"),
     MEANS("viscous time-step coefficient (eq. 5.2)")},
    {KEY("alpha", KT_NUMBER), AT(case_t, alpha), GE(0), DERIVED("0.1 with a [terrain], else 0.02"),
     MEANS("Monaghan artificial viscosity coefficient")},
    {KEY("theta_p", KT_NUMBER), AT(case_t, theta_p), IN(0, 1),
     DERIVED("0.25 with a [terrain], else 0.2"),
     MEANS("partial smoothing of pressure (SPHERA)")},
    {KEY("theta_u", KT_NUMBER), AT(case_t, theta_u), IN(0, 1),
     DERIVED("0 with a [terrain], else 0.2"),
     MEANS("partial smoothing of velocity (SPHERA)")},
    {KEY("delta", KT_NUMBER), AT(case_t, delta), IN(0, 1), PRESET("0"),
     MEANS("delta-SPH density diffusion coefficient (Fourtakas); 0 = off")},
    {KEY("rho_min", KT_NUMBER), AT(case_t, rho_min), IN(0, 1), .lo_open = 1, .hi_open = 1,
     PRESET("0.8"), MEANS("a density below rho_min rho0 stops the run as unstable")},
    {KEY("rho_max", KT_NUMBER), AT(case_t, rho_max), GT(1), PRESET("1.2"),
     MEANS("a density above rho_max rho0 stops the run as unstable")},
    {KEY("dt_min", KT_NUMBER), AT(case_t, dt_min), GT(0), PRESET("1e-9"),
     MEANS("a time step below this (s) stops the run")},
    {KEY("boundary_refresh", KT_NUMBER), AT(case_t, boundary_refresh), IN(0, 1),
     DERIVED("0.1 with a [terrain], else 0"),
     MEANS("reuse the ray-swept SA terms until a move of this * dx; 0 = every step")},
    {KEY("boundary_rays", KT_INTEGER), AT(case_t, boundary_rays), IN(0, 4096), PRESET("0"),
     MEANS("rays of the SA sweep (2D count, 3D Gauss nodes); 0 = 96 in 2D, 16 in 3D")},
    {KEY("wall_reaction", KT_NUMBER), AT(case_t, wall_reaction), IN(0, 10),
     DERIVED("0 with a [terrain], else 1"),
     MEANS("factor of SPHERA's elastic wall reaction within dx/4 of a face; 0 = off")},
};

static const key_row run_keys[] = {
    {KEY("t_end", KT_NUMBER), AT(case_t, t_end), GT(0), REQUIRED,
     MEANS("simulated end time (s)")},
    {KEY("output_interval", KT_NUMBER), AT(case_t, output_interval), GT(0),
     DERIVED("t_end / 20"), MEANS("simulated time between snapshots (s)")},
    {KEY("checkpoint_interval", KT_NUMBER), AT(case_t, checkpoint_interval), GT(0),
     DERIVED("output_interval"), MEANS("simulated time between checkpoints (s)")},
    {KEY("snapshot_deflate", KT_INTEGER), AT(case_t, snapshot_deflate), IN(0, 9), PRESET("0"),
     MEANS("zlib level of the snapshots and checkpoints; 0 = uncompressed")},
    {KEY("flow_interval", KT_NUMBER), AT(case_t, flow_interval), GT(0),
     DERIVED("output_interval / 10"),
     MEANS("simulated time between the rows of run/flow.csv (inlets and outlets) (s)")},
};

enum { SHAPE = 1 }; /* the group of a wall's shape keys */
static const key_row wall_keys[] = {
    {KEY("polyline", KT_COORDS), AT(case_wall, coords), AUX(case_wall, ncoords),
     FLAG(case_wall, shape, CASE_WALL_POLYLINE), .only_dim = 2, .group = SHAPE, ZERO(""),
     MEANS("consecutive segments through x y points (m)")},
    {KEY("box", KT_BOX), AT(case_wall, box_lo), AUX(case_wall, box_hi),
     FLAG(case_wall, shape, CASE_WALL_BOX), .group = SHAPE, ZERO(""),
     MEANS("the sides of a box (m), less the open ones")},
    {KEY("face", KT_COORDS), AT(case_wall, coords), AUX(case_wall, ncoords),
     FLAG(case_wall, shape, CASE_WALL_FACE), .only_dim = 3, .group = SHAPE, ZERO(""),
     MEANS("one triangle or planar convex quad (m)")},
    {KEY("open", KT_SIDES), AT(case_wall, open), DERIVED("top"),
     MEANS("box walls only: the sides left out")},
    {KEY("slip", KT_WORD), AT(case_wall, slip), .words = "free|no", PRESET("free"),
     MEANS("free-slip or no-slip wall")},
    {KEY("velocity", KT_VECTOR), AT(case_wall, velocity), ZERO("0"),
     MEANS("wall velocity (m/s)")},
};

static const key_row block_keys[] = {
    {KEY("box", KT_BOX), AT(case_block, lo), AUX(case_block, hi), REQUIRED,
     MEANS("the water volume (m)")},
    {KEY("level", KT_NUMBER), AT(case_block, level), ANY,
     DERIVED("the block top (y1 in 2D, z1 in 3D)"),
     MEANS("free-surface height of the hydrostatic initial state (m)")},
    {KEY("velocity", KT_VECTOR), AT(case_block, velocity), ZERO("0"),
     MEANS("initial velocity of its particles (m/s)")},
};

static const key_row terrain_keys[] = {
    {KEY("dem", KT_PATH), AT(case_terrain, dem), REQUIRED, MEANS("any GDAL raster with a CRS")},
    {KEY("crs", KT_STRING), AT(case_terrain, crs), .n = 256, PRESET("auto"),
     MEANS("target CRS: auto, or anything GDAL accepts")},
    {KEY("clip", KT_LIST), AT(case_terrain, clip), .n = 4, FLAG(case_terrain, has_clip, 1),
     ZERO("the whole DEM"), MEANS("the study box xmin ymin xmax ymax (target CRS)")},
    {KEY("cell", KT_NUMBER), AT(case_terrain, cell), GE(0), PRESET("0"),
     MEANS("output cell size (m); 0 = native")},
    {KEY("resample", KT_WORD), AT(case_terrain, resample),
     .words = "auto|average|bilinear|cubic|nearest", PRESET("auto"),
     MEANS("resampling of the DEM onto the output grid")},
    {KEY("fill_distance", KT_NUMBER), AT(case_terrain, fill_distance), IN(0, 1000), PRESET("4"),
     MEANS("NODATA holes are filled from up to this many cells away; 0 = no filling")},
    {KEY("study_area", KT_PATH), AT(case_terrain, study_area), ZERO("the whole grid"),
     MEANS("polygons: cells outside become no-data")},
    {KEY("manning_map", KT_PATH), AT(case_terrain, manning_map), ZERO("none"),
     MEANS("Manning n (s m^-1/3) per cell: a GDAL raster with a CRS, or OGR polygons")},
    {KEY("manning_attribute", KT_STRING), AT(case_terrain, manning_attribute), .n = 64,
     PRESET("manning"), MEANS("the polygons' attribute holding n")},
    {KEY("origin", KT_LIST), AT(case_terrain, origin), .n = 3, FLAG(case_terrain, has_origin, 1),
     DERIVED("the grid's lower-left corner, z 0"),
     MEANS("local origin x y z (map) subtracted from map coordinates")},
};

static const key_row perimeter_keys[] = {
    {KEY("simplify", KT_NUMBER), AT(case_perimeter, simplify), GE(0), PRESET("0"),
     MEANS("merge cells planar within this height (m) into larger faces; 0 = off")},
    {KEY("nodata", KT_WORD), AT(case_perimeter, nodata_walls), .words = "outflow|wall",
     PRESET("wall"), MEANS("vertical walls where the terrain meets no-data cells, or none")},
    {KEY("wall_height", KT_NUMBER), AT(case_perimeter, wall_height), GT(0), DERIVED("10 dx"),
     MEANS("wall tops above the highest terrain or water (m)")},
    {KEY("slip", KT_WORD), AT(case_perimeter, slip), .words = "free|no", PRESET("free"),
     MEANS("the terrain's slip condition")},
};

static const key_row water_keys[] = {
    {KEY("polygons", KT_PATH), AT(case_water, polygons), REQUIRED,
     MEANS("OGR polygons, one water body per feature")},
    {KEY("level_attribute", KT_STRING), AT(case_water, level_attribute), .n = 64,
     PRESET("level"), MEANS("the feature attribute holding the level")},
    {KEY("level", KT_NUMBER), AT(case_water, level), ANY, FLAG(case_water, has_level, 1),
     ZERO("the feature's attribute"), MEANS("water-surface elevation for every feature (m)")},
    {KEY("mode", KT_WORD), AT(case_water, mode), .words = "level|flat_lake", PRESET("level"),
     MEANS("flat_lake: the lake surface is found in the DEM")},
    {KEY("lake_eps", KT_NUMBER), AT(case_water, lake_eps), GT(0), PRESET("0.05"),
     MEANS("tolerance of the flat lake surface (m)")},
    {KEY("bathymetry", KT_WORD), AT(case_water, bathymetry), .words = "none|thalweg",
     PRESET("none"), MEANS("rebuild the bed under a lake whose DEM shows only its surface")},
    {KEY("thalweg", KT_LIST), AT(case_water, thalweg), .n = 4, FLAG(case_water, has_thalweg, 1),
     ZERO("required with bathymetry = thalweg"),
     MEANS("x0 y0 x1 y1 (map): from the dam toe to the most upstream point of the lake")},
    {KEY("volume", KT_NUMBER), AT(case_water, volume), GE(0), PRESET("0"),
     MEANS("with thalweg: fit the rebuilt bed to this volume (m3); 0 = keep")},
};

static const key_row region_keys[] = {
    {KEY("polygons", KT_PATH), AT(case_region, polygons), REQUIRED,
     MEANS("cells whose centre is inside ...")},
    {KEY("z", KT_NUMBER), AT(case_region, z), ANY, REQUIRED,
     MEANS("... get this terrain elevation (m)")},
};

static const key_row dam_keys[] = {
    {KEY("polygons", KT_PATH), AT(case_dam, polygons), REQUIRED,
     MEANS("dam footprints: polygons, or lines buffered by width")},
    {KEY("width", KT_NUMBER), AT(case_dam, width), GE(0), PRESET("0"),
     MEANS("width of a line dam (m); 0 = two grid cells")},
};

static const key_row structure_keys[] = {
    {KEY("mesh", KT_PATH), AT(case_structure, mesh), REQUIRED,
     MEANS("a mesh Assimp reads (PLY, STL, OBJ, ...)")},
    {KEY("position", KT_LIST), AT(case_structure, position), .n = 3, PRESET("0 0 0"),
     MEANS("where the mesh origin goes: x y z (map)")},
    {KEY("rotation", KT_NUMBER), AT(case_structure, rotation), IN(-360, 360), PRESET("0"),
     MEANS("degrees counter-clockwise about the vertical")},
    {KEY("scale", KT_NUMBER), AT(case_structure, scale), GT(0), PRESET("1"),
     MEANS("scale factor of the mesh")},
    {KEY("slip", KT_WORD), AT(case_structure, slip), .words = "free|no", PRESET("free"),
     MEANS("the structure's slip condition")},
};

static const key_row outputs_keys[] = {
    {KEY("grid_cell", KT_NUMBER), AT(case_outputs, grid_cell), GE(0), PRESET("0"),
     MEANS("cell of run/grids.h5 (m), a whole multiple of the terrain cell; 0 = the terrain cell")},
    {KEY("grid_interval", KT_NUMBER), AT(case_outputs, grid_interval), GT(0),
     DERIVED("output_interval"), MEANS("time series of depth and q (s)")},
    {KEY("threshold", KT_NUMBER), AT(case_outputs, threshold), GT(0), PRESET("0.05"),
     MEANS("depth that counts as wet (m)")},
    {KEY("spray_filter", KT_YESNO), AT(case_outputs, spray_filter), PRESET("no"),
     MEANS("SPHERA's compact-column filter")},
    {KEY("min_particles", KT_NUMBER), AT(case_outputs, min_particles), IN(1, 1000), PRESET("1"),
     MEANS("a column with fewer particles counts as dry")},
    {KEY("monitor_interval", KT_NUMBER), AT(case_outputs, monitor_interval), GT(0),
     DERIVED("output_interval / 10, at most 1 s"),
     MEANS("hydrographs and monitor samples: spate-points' time resolution (s)")},
    {KEY("points", KT_PATH), AT(case_outputs, points), ZERO("none"), MEANS("monitor points")},
    {KEY("lines", KT_PATH), AT(case_outputs, lines), ZERO("none"),
     MEANS("monitor lines, sampled every dx")},
};

static const key_row section_keys[] = {
    {KEY("lines", KT_PATH), AT(case_section, lines), REQUIRED,
     MEANS("a flow-rate section: the vertical surface over these plan lines")},
};

static const key_row damage_keys[] = {
    {KEY("substations", KT_PATH), AT(case_damage, substations), ZERO("none"),
     MEANS("electrical substations (polygons)")},
    {KEY("type_attribute", KT_STRING), AT(case_damage, type_attribute), .n = 64, PRESET("type"),
     MEANS("the attribute holding HV / MV / LV (or 1 / 2 / 3)")},
    {KEY("value_hv", KT_NUMBER), AT(case_damage, value[0]), GE(0), PRESET("41000"),
     MEANS("value of an HV substation")},
    {KEY("value_mv", KT_NUMBER), AT(case_damage, value[1]), GE(0), PRESET("16400"),
     MEANS("value of an MV substation")},
    {KEY("value_lv", KT_NUMBER), AT(case_damage, value[2]), GE(0), PRESET("8200"),
     MEANS("value of an LV substation")},
    {KEY("currency", KT_STRING), AT(case_damage, currency), .n = 64,
     PRESET("EUR-2018 (HAZUS-MH via SPHERA)"), MEANS("unit of the values, stated in the outputs")},
    {KEY("pos_full", KT_NUMBER), AT(case_damage, pos_full), GT(0), PRESET("0.52"),
     MEANS("probability of an outage start is 1 at and above this depth (m)")},
    {KEY("pos_slope", KT_NUMBER), AT(case_damage, pos_slope), GT(0), PRESET("1.92"),
     MEANS("... and pos_slope x depth below it (1/m)")},
    {KEY("eos_threshold", KT_NUMBER), AT(case_damage, eos_threshold), IN(0, 1), PRESET("0.49"),
     MEANS("an outage starts when the probability exceeds it")},
    {KEY("restoration_h", KT_NUMBER), AT(case_damage, restoration_h), GT(0), PRESET("11"),
     MEANS("restoration window of the expected outage status (h)")},
    {KEY("buildings", KT_PATH), AT(case_damage, buildings), ZERO("none"),
     MEANS("buildings or land use with a class (polygons)")},
    {KEY("class_attribute", KT_STRING), AT(case_damage, class_attribute), .n = 64,
     PRESET("class"), MEANS("the attribute naming a curve of the curves file")},
    {KEY("curves", KT_PATH), AT(case_damage, curves), DERIVED("data/damage/jrc_europe.csv"),
     MEANS("depth-damage curves (CSV), chosen by spate-damage when not given")},
};

enum { LAW = 2 }; /* the group of an inlet's law keys */
static const key_row inlet_keys[] = {
    {KEY("section", KT_COORDS), AT(case_inlet, coords), AUX(case_inlet, ncoords), REQUIRED,
     MEANS("2D: a segment x0 y0 x1 y1; 3D: a planar convex polygon x y z ... (m)")},
    {KEY("discharge", KT_PATH), AT(case_inlet, discharge),
     FLAG(case_inlet, law, CASE_INLET_DISCHARGE), .group = LAW, ZERO(""),
     MEANS("hydrograph CSV: time (s), discharge (m3/s; m2/s in 2D), linear between rows")},
    {KEY("velocity", KT_NUMBER), AT(case_inlet, velocity), GT(0),
     FLAG(case_inlet, law, CASE_INLET_VELOCITY), .group = LAW, ZERO(""),
     MEANS("constant speed of the water through the section (m/s)")},
    {KEY("level", KT_NUMBER), AT(case_inlet, level), ANY, FLAG(case_inlet, has_level, 1),
     DERIVED("the section's top"),
     MEANS("water level at the section (m): hydrostatic pressure, dry above it")},
    {KEY("direction", KT_VECTOR), AT(case_inlet, direction),
     DERIVED("towards the domain box's middle"), MEANS("the side of the section the water enters")},
};

static const key_row outlet_keys[] = {
    {KEY("section", KT_COORDS), AT(case_outlet, coords), AUX(case_outlet, ncoords), REQUIRED,
     MEANS("2D: a segment x0 y0 x1 y1; 3D: a planar convex polygon x y z ... (m)")},
    {KEY("direction", KT_VECTOR), AT(case_outlet, direction),
     DERIVED("away from the domain box's middle"),
     MEANS("the side of the section where water leaves the domain")},
    {KEY("level", KT_NUMBER), AT(case_outlet, level), ANY, FLAG(case_outlet, has_level, 1),
     ZERO("none: a free outflow"),
     MEANS("a fixed water level at the outlet (m): the buffer past it holds its hydrostatic pressure")},
};

/* ---------------------------------------------------------------- sections */

#define NOFLAG ((size_t)-1)
#define NSEC_MAX 20
#define COUNT(a) ((int)(sizeof a / sizeof a[0]))

typedef struct ctx ctx;
typedef struct sec_def sec_def;

/* One object of a section kind: [domain] (the case itself), [terrain] or [wall:tank]. */
typedef struct {
    const sec_def *s;
    int idx;                       /* among the section's objects */
    char *p;                       /* its struct */
    int line;                      /* its header line, 0 = absent */
    char name[CASE_NAME_MAX + 16]; /* for messages: "wall:tank", "terrain" */
} object;

/* A section kind: its key table and where its objects live in case_t. */
struct sec_def {
    const char *name;
    const key_row *keys;
    int nkeys;
    int named;                  /* [name:OBJ] sections, else a single [name] */
    int in_case;                /* single, its keys live in case_t itself ([domain] ... [run]) */
    int needs_terrain;          /* a georeferenced section: only with [terrain] */
    size_t arr_off, count_off;  /* the object (array) in case_t; named: the count */
    size_t size, name_off, line_off; /* named: name_off; line_off NOFLAG for in_case ones */
    int max;                    /* named: objects at most */
    const char *example;        /* a name for the "needs a name" message */
    const char *group_name;     /* what the group keys choose ("shape") */
    /* cross-key checks and derived defaults, once the file is read; runs for every object of
     * a named section and always (present or not) for a single one; 0 or -1 after fail() */
    int (*check)(ctx *x, const object *o);
};

static int domain_check(ctx *x, const object *o);
static int fluid_check(ctx *x, const object *o);
static int numerics_check(ctx *x, const object *o);
static int run_check(ctx *x, const object *o);
static int wall_check(ctx *x, const object *o);
static int block_check(ctx *x, const object *o);
static int terrain_check(ctx *x, const object *o);
static int perimeter_check(ctx *x, const object *o);
static int water_check(ctx *x, const object *o);
static int outputs_check(ctx *x, const object *o);
static int inlet_check(ctx *x, const object *o);
static int outlet_check(ctx *x, const object *o);
static int structure_check(ctx *x, const object *o);

#define IN_CASE(nm, keys, chk) \
    {nm, keys, COUNT(keys), 0, 1, 0, 0, 0, sizeof(case_t), NOFLAG, NOFLAG, 1, NULL, NULL, chk}
#define SINGLE(nm, keys, st, field, chk)                                                       \
    {nm, keys, COUNT(keys), 0, 0, 1, offsetof(case_t, field), 0, sizeof(st), NOFLAG,          \
     offsetof(st, line), 1, NULL, NULL, chk}
#define NAMED(nm, keys, st, arr, cnt, mx, geo, ex, chk)                                        \
    {nm, keys, COUNT(keys), 1, 0, geo, offsetof(case_t, arr), offsetof(case_t, cnt), sizeof(st), \
     offsetof(st, name), offsetof(st, line), mx, ex, NULL, chk}

/* in the order of the "unknown section" message and of the checks after the parse */
static const sec_def secs[] = {
    IN_CASE("domain", domain_keys, domain_check),
    IN_CASE("fluid", fluid_keys, fluid_check),
    IN_CASE("numerics", numerics_keys, numerics_check),
    IN_CASE("run", run_keys, run_check),
    {"wall", wall_keys, COUNT(wall_keys), 1, 0, 0, offsetof(case_t, walls),
     offsetof(case_t, nwalls), sizeof(case_wall), offsetof(case_wall, name),
     offsetof(case_wall, line), CASE_MAX_WALLS, "tank", "shape", wall_check},
    NAMED("block", block_keys, case_block, blocks, nblocks, CASE_MAX_BLOCKS, 0, "water",
          block_check),
    {"terrain", terrain_keys, COUNT(terrain_keys), 0, 0, 0, offsetof(case_t, terrain), 0,
     sizeof(case_terrain), NOFLAG, offsetof(case_terrain, line), 1, NULL, NULL, terrain_check},
    SINGLE("perimeter", perimeter_keys, case_perimeter, perimeter, perimeter_check),
    NAMED("water", water_keys, case_water, water, nwater, CASE_MAX_WATER, 1, "main",
          water_check),
    NAMED("region", region_keys, case_region, regions, nregions, CASE_MAX_REGIONS, 1, "main",
          NULL),
    NAMED("dam", dam_keys, case_dam, dams, ndams, CASE_MAX_DAMS, 1, "main", NULL),
    NAMED("structure", structure_keys, case_structure, structures, nstructures,
          CASE_MAX_STRUCTURES, 1, "main", structure_check),
    SINGLE("outputs", outputs_keys, case_outputs, outputs, outputs_check),
    NAMED("section", section_keys, case_section, sections, nsections, CASE_MAX_SECTIONS, 1,
          "main", NULL),
    SINGLE("damage", damage_keys, case_damage, damage, NULL),
    {"inlet", inlet_keys, COUNT(inlet_keys), 1, 0, 0, offsetof(case_t, inlets),
     offsetof(case_t, ninlets), sizeof(case_inlet), offsetof(case_inlet, name),
     offsetof(case_inlet, line), CASE_MAX_INLETS, "up", "law", inlet_check},
    NAMED("outlet", outlet_keys, case_outlet, outlets, noutlets, CASE_MAX_OUTLETS, 0, "down",
          outlet_check),
};
#define NSEC COUNT(secs)
_Static_assert(sizeof secs / sizeof secs[0] <= NSEC_MAX, "NSEC_MAX too small");

/* ---------------------------------------------------------------- parse state */

#define RAW_MAX 8
/* What the file gave for one key of one object. */
typedef struct {
    int line;            /* 0 = not given */
    int n;               /* vector and box: numbers found (may exceed RAW_MAX; RAW_MAX kept) */
    double v[RAW_MAX];
} given_key;

struct ctx {
    case_t *c;
    /* reader state */
    FILE *f;
    char *buf;
    size_t bufcap;
    int lineno;
    int cont;               /* the current line continues the previous key's value */
    int keys_since_header;  /* a key was handled since the last section header (inih's prev_name) */
    int read_errno;         /* getline failed with this (0 = end of file) */
    /* current section */
    const sec_def *sec;     /* NULL before the first header */
    int idx;
    char secname[300];
    int in_case_line[NSEC_MAX]; /* header line of [domain] .. [run], 0 = not seen */
    given_key *given;       /* one per key of every possible object (given_slot) */
    /* first error */
    int err, err_line;
    char msg[1400];
};

static void fail(ctx *x, int line, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static void fail(ctx *x, int line, const char *fmt, ...) {
    if (x->err) return;
    x->err = 1;
    x->err_line = line;
    int k = line > 0 ? snprintf(x->msg, sizeof x->msg, "%s:%d: ", x->c->path, line)
                     : snprintf(x->msg, sizeof x->msg, "%s: ", x->c->path);
    if (k < 0) k = 0;
    if ((size_t)k >= sizeof x->msg) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(x->msg + k, sizeof x->msg - k, fmt, ap);
    va_end(ap);
}

/* The number of given_key slots: every key of every object any section may have. */
static size_t given_slots(void) {
    size_t n = 0;
    for (int s = 0; s < NSEC; s++) n += (size_t)secs[s].max * (size_t)secs[s].nkeys;
    return n;
}

/* The slot of key k of object idx of section s. */
static given_key *given_slot(ctx *x, const sec_def *s, int idx, int k) {
    size_t base = 0;
    for (const sec_def *t = secs; t < s; t++) base += (size_t)t->max * (size_t)t->nkeys;
    return &x->given[base + (size_t)idx * (size_t)s->nkeys + (size_t)k];
}

/* The row of key `name` in section s, or -1. */
static int key_index(const sec_def *s, const char *name) {
    for (int k = 0; k < s->nkeys; k++)
        if (strcmp(s->keys[k].name, name) == 0) return k;
    return -1;
}

/* The line where object o got key `name`, 0 if it did not (name must be in o's table). */
static int given_line(ctx *x, const object *o, const char *name) {
    return given_slot(x, o->s, o->idx, key_index(o->s, name))->line;
}

static char *object_ptr(case_t *c, const sec_def *s, int idx) {
    return (char *)c + s->arr_off + (size_t)idx * s->size;
}

/* The number of objects of section s in the case (in_case and single: 1, present or not). */
static int object_count(const case_t *c, const sec_def *s) {
    return s->named ? *(const int *)((const char *)c + s->count_off) : 1;
}

/* Fills *o with object idx of section s: its struct, header line and name for messages. */
static void object_at(ctx *x, const sec_def *s, int idx, object *o) {
    o->s = s;
    o->idx = idx;
    o->p = object_ptr(x->c, s, idx);
    o->line = s->line_off == NOFLAG ? x->in_case_line[s - secs] : *(int *)(o->p + s->line_off);
    if (s->named) snprintf(o->name, sizeof o->name, "%s:%s", s->name, o->p + s->name_off);
    else snprintf(o->name, sizeof o->name, "%s", s->name);
}

/* ---------------------------------------------------------------- values */

static int is_sep(int ch) { return ch == ',' || isspace((unsigned char)ch); }

/* One number: the whole token, finite. */
static int num_token(const char *s, size_t len, double *v) {
    char tok[128];
    if (len == 0 || len >= sizeof tok) return -1;
    memcpy(tok, s, len);
    tok[len] = 0;
    char *end;
    errno = 0;
    double d = strtod(tok, &end);
    if (end == tok || *end != 0) return -1;
    if (!isfinite(d)) return -1;
    *v = d;
    return 0;
}

static void trim_copy(char *dst, size_t cap, const char *s) {
    while (isspace((unsigned char)*s)) s++;
    size_t n = strlen(s);
    while (n > 0 && isspace((unsigned char)s[n - 1])) n--;
    if (n >= cap) n = cap - 1;
    memcpy(dst, s, n);
    dst[n] = 0;
}

/* One number into *v, or -1 after fail() ("missing value" or "expected a number"). */
static int get_num(ctx *x, int line, const char *key, const char *value, double *v) {
    char t[256];
    trim_copy(t, sizeof t, value);
    if (num_token(t, strlen(t), v) == 0) return 0;
    if (!*t) fail(x, line, "[%s] %s: missing value (expected a number)", x->secname, key);
    else fail(x, line, "[%s] %s: expected a number, got '%s'", x->secname, key, t);
    return -1;
}

/* A list of numbers separated by blanks or commas; appends to out[*n..cap), counting every number
 * in *n even past cap. */
static int get_list(ctx *x, int line, const char *key, const char *value, double *out, int cap,
                    int *n) {
    const char *s = value;
    for (;;) {
        while (*s && is_sep(*s)) s++;
        if (!*s) break;
        const char *e = s;
        while (*e && !is_sep(*e)) e++;
        double d;
        if (num_token(s, (size_t)(e - s), &d) < 0) {
            fail(x, line, "[%s] %s: expected numbers, got '%.*s'", x->secname, key,
                 (int)(e - s) > 60 ? 60 : (int)(e - s), s);
            return -1;
        }
        if (*n < cap) out[*n] = d;
        (*n)++;
        s = e;
    }
    return 0;
}

/* The numeric range of row K as the docs write it: "> 0", ">= 0", "[1, 3]", "(0, 1)", or ""
 * when unbounded. `in` gets "in " for a bracketed range, as messages say it. */
static void numeric_range(const key_row *K, char *out, size_t cap, const char **in) {
    *in = "";
    if (!isfinite(K->lo) && !isfinite(K->hi)) snprintf(out, cap, "%s", "");
    else if (!isfinite(K->hi)) snprintf(out, cap, "%s %g", K->lo_open ? ">" : ">=", K->lo);
    else {
        snprintf(out, cap, "%c%g, %g%c", K->lo_open ? '(' : '[', K->lo, K->hi,
                 K->hi_open ? ')' : ']');
        *in = "in ";
    }
}

/* v in the range of row K (0), or -1 after fail() "must be > 0, got -1". */
static int need_range(ctx *x, int line, const key_row *K, double v) {
    int ok = (K->lo_open ? v > K->lo : v >= K->lo) && (K->hi_open ? v < K->hi : v <= K->hi);
    if (ok) return 0;
    char r[64];
    const char *in;
    numeric_range(K, r, sizeof r, &in);
    fail(x, line, "[%s] %s: must be %s%s, got %g", x->secname, K->name, in, r, v);
    return -1;
}

/* Word i of a '|'-separated list into buf; 0, or -1 past the last. */
static int word_at(const char *words, int i, char *buf, size_t cap) {
    const char *p = words;
    for (int j = 0; j < i; j++) {
        p = strchr(p, '|');
        if (!p) return -1;
        p++;
    }
    size_t n = strcspn(p, "|");
    if (n >= cap) n = cap - 1;
    memcpy(buf, p, n);
    buf[n] = 0;
    return 0;
}

/* The words of a '|'-separated list joined as "a, b or c", each wrapped in q ("'" or ""). */
static void words_text(const char *words, const char *q, char *out, size_t cap) {
    int n = 0;
    char w[64];
    while (word_at(words, n, w, sizeof w) == 0) n++;
    out[0] = 0;
    for (int i = 0; i < n; i++) {
        word_at(words, i, w, sizeof w);
        size_t len = strlen(out);
        snprintf(out + len, cap - len, "%s%s%s%s", i == 0 ? "" : i == n - 1 ? " or " : ", ", q, w,
                 q);
    }
}

/* ---------------------------------------------------------------- one parser per type */

/* Each parser reads `value` for row K of the current object (struct at obj, what the file gave
 * in *g) and returns 0, or -1 after fail() naming the line, the section and the key. */
typedef int key_parser(ctx *x, int line, const key_row *K, const char *value, char *obj,
                       given_key *g);

static int parse_number(ctx *x, int line, const key_row *K, const char *value, char *obj,
                        given_key *g) {
    (void)g;
    double v;
    if (get_num(x, line, K->name, value, &v) < 0 || need_range(x, line, K, v) < 0) return -1;
    *(double *)(obj + K->off) = v;
    return 0;
}

static int parse_number_auto(ctx *x, int line, const key_row *K, const char *value, char *obj,
                             given_key *g) {
    (void)g;
    char t[64];
    double v;
    trim_copy(t, sizeof t, value);
    if (strcasecmp(t, "auto") == 0) {
        *(double *)(obj + K->off) = 0;
        return 0;
    }
    if (num_token(t, strlen(t), &v) < 0) {
        fail(x, line, "[%s] %s: expected a number or 'auto', got '%s'", x->secname, K->name, t);
        return -1;
    }
    if (need_range(x, line, K, v) < 0) return -1;
    *(double *)(obj + K->off) = v;
    return 0;
}

static int parse_integer(ctx *x, int line, const key_row *K, const char *value, char *obj,
                         given_key *g) {
    (void)g;
    double v;
    if (get_num(x, line, K->name, value, &v) < 0 || need_range(x, line, K, v) < 0) return -1;
    if (v != (int)v) {
        fail(x, line, "[%s] %s: must be an integer, got %s", x->secname, K->name, value);
        return -1;
    }
    *(int *)(obj + K->off) = (int)v;
    return 0;
}

static int parse_dim(ctx *x, int line, const key_row *K, const char *value, char *obj,
                     given_key *g) {
    (void)g;
    char t[64];
    trim_copy(t, sizeof t, value);
    if (strcmp(t, "2") != 0 && strcmp(t, "3") != 0) {
        fail(x, line, "[%s] %s: must be 2 or 3, got '%s'", x->secname, K->name, t);
        return -1;
    }
    *(int *)(obj + K->off) = t[0] - '0';
    return 0;
}

/* The index of the (trimmed, case-insensitive) value among `words`, or -1 after fail(). */
static int get_word(ctx *x, int line, const char *key, const char *value, const char *words,
                    const char *expect_words) {
    char t[128], w[64];
    trim_copy(t, sizeof t, value);
    for (int i = 0; word_at(words, i, w, sizeof w) == 0; i++)
        if (strcasecmp(t, w) == 0) return i;
    char expect[256];
    words_text(expect_words, "'", expect, sizeof expect);
    fail(x, line, "[%s] %s: expected %s, got '%s'", x->secname, key, expect, t);
    return -1;
}

static int parse_word(ctx *x, int line, const key_row *K, const char *value, char *obj,
                      given_key *g) {
    (void)g;
    int w = get_word(x, line, K->name, value, K->words, K->words);
    if (w < 0) return -1;
    *(int *)(obj + K->off) = w;
    return 0;
}

static int parse_yesno(ctx *x, int line, const key_row *K, const char *value, char *obj,
                       given_key *g) {
    (void)g;
    int w = get_word(x, line, K->name, value, "no|yes", "yes|no");
    if (w < 0) return -1;
    *(int *)(obj + K->off) = w;
    return 0;
}

/* vector and box: the numbers are kept raw in *g until dim is known (check_dim_counts) */
static int parse_raw(ctx *x, int line, const key_row *K, const char *value, char *obj,
                     given_key *g) {
    (void)obj;
    g->n = 0;
    if (get_list(x, line, K->name, value, g->v, RAW_MAX, &g->n) < 0) return -1;
    if (g->n == 0) {
        fail(x, line, "[%s] %s: missing value (expected numbers)", x->secname, K->name);
        return -1;
    }
    return 0;
}

static int parse_list(ctx *x, int line, const key_row *K, const char *value, char *obj,
                      given_key *g) {
    (void)g;
    double t[16];
    int n = 0;
    if (get_list(x, line, K->name, value, t, 16, &n) < 0) return -1;
    if (n != K->n) {
        fail(x, line, "[%s] %s: expected %d numbers, got %d", x->secname, K->name, K->n, n);
        return -1;
    }
    memcpy(obj + K->off, t, sizeof(double) * (size_t)n);
    return 0;
}

/* coords: appends (the first line and every continuation line) to the object's list */
static int parse_coords(ctx *x, int line, const key_row *K, const char *value, char *obj,
                        given_key *g) {
    (void)g;
    int *n = (int *)(obj + K->aux_off);
    if (get_list(x, line, K->name, value, (double *)(obj + K->off), CASE_MAX_COORDS, n) < 0)
        return -1;
    if (*n > CASE_MAX_COORDS) {
        fail(x, line, "[%s] %s: too many numbers (%d, at most %d)", x->secname, K->name, *n,
             CASE_MAX_COORDS);
        return -1;
    }
    return 0;
}

static int parse_periodic(ctx *x, int line, const key_row *K, const char *value, char *obj,
                          given_key *g) {
    (void)g;
    double v[2];
    int n = 0;
    if (get_list(x, line, K->name, value, v, 2, &n) < 0) return -1;
    if (n != 2) {
        fail(x, line, "[%s] %s: expected 2 numbers (lo hi), got %d", x->secname, K->name, n);
        return -1;
    }
    if (!(v[1] > v[0])) {
        fail(x, line, "[%s] %s: hi must be > lo, got lo %g, hi %g", x->secname, K->name, v[0],
             v[1]);
        return -1;
    }
    *(double *)(obj + K->off) = v[0];
    *(double *)(obj + K->aux_off) = v[1];
    return 0;
}

/* The index of side word s[0..len) in side_names, or -1. */
static int side_index(const char *s, size_t len) {
    for (int i = 0; i < NSIDES; i++)
        if (strlen(side_names[i]) == len && strncasecmp(s, side_names[i], len) == 0) return i;
    return -1;
}

static int parse_sides(ctx *x, int line, const key_row *K, const char *value, char *obj,
                       given_key *g) {
    (void)g;
    int f = 0, words = 0, none = 0;
    const char *s = value;
    for (;;) {
        while (*s && is_sep(*s)) s++;
        if (!*s) break;
        const char *e = s;
        while (*e && !is_sep(*e)) e++;
        int k = side_index(s, (size_t)(e - s));
        if (k < 0) {
            fail(x, line,
                 "[%s] %s: unknown side '%.*s' (expected xmin, xmax, ymin, ymax, zmin, zmax, top or "
                 "none)",
                 x->secname, K->name, (int)(e - s) > 40 ? 40 : (int)(e - s), s);
            return -1;
        }
        if (side_bits[k] == 0) none = 1;
        f |= side_bits[k];
        words++;
        s = e;
    }
    if (words == 0) {
        fail(x, line, "[%s] %s: missing value (expected sides such as 'top', or 'none')",
             x->secname, K->name);
        return -1;
    }
    if (none && words > 1) {
        fail(x, line, "[%s] %s: 'none' cannot be combined with other sides", x->secname, K->name);
        return -1;
    }
    *(int *)(obj + K->off) = f;
    return 0;
}

/* A path from the case file, relative to the case file's folder unless absolute. */
static int parse_path(ctx *x, int line, const key_row *K, const char *value, char *obj,
                      given_key *g) {
    (void)g;
    char t[CASE_PATH_MAX];
    trim_copy(t, sizeof t, value);
    if (!*t) {
        fail(x, line, "[%s] %s: missing value (expected a file name)", x->secname, K->name);
        return -1;
    }
    const char *slash = strrchr(x->c->path, '/');
    int dirlen = t[0] == '/' || !slash ? 0 : (int)(slash - x->c->path) + 1;
    if ((size_t)dirlen + strlen(t) >= CASE_PATH_MAX) {
        fail(x, line, "[%s] %s: path too long", x->secname, K->name);
        return -1;
    }
    char *out = obj + K->off;
    memcpy(out, x->c->path, (size_t)dirlen);
    memcpy(out + dirlen, t, strlen(t) + 1);
    return 0;
}

static int parse_string(ctx *x, int line, const key_row *K, const char *value, char *obj,
                        given_key *g) {
    (void)g;
    char t[CASE_PATH_MAX];
    trim_copy(t, sizeof t, value);
    if (!*t || strlen(t) >= (size_t)K->n) {
        fail(x, line, "[%s] %s: %s", x->secname, K->name, *t ? "value too long" : "missing value");
        return -1;
    }
    memcpy(obj + K->off, t, strlen(t) + 1);
    return 0;
}

static const struct {
    const char *name; /* as case_key_info shows it */
    key_parser *parse;
} key_types[KT_NTYPES] = {
    [KT_NUMBER] = {"number", parse_number},
    [KT_NUMBER_AUTO] = {"number or auto", parse_number_auto},
    [KT_INTEGER] = {"integer", parse_integer},
    [KT_DIM] = {"integer", parse_dim},
    [KT_WORD] = {"word", parse_word},
    [KT_YESNO] = {"yes or no", parse_yesno},
    [KT_VECTOR] = {"vector", parse_raw},
    [KT_BOX] = {"box", parse_raw},
    [KT_LIST] = {"numbers", parse_list},
    [KT_COORDS] = {"coordinates", parse_coords},
    [KT_PERIODIC] = {"lo hi", parse_periodic},
    [KT_SIDES] = {"sides", parse_sides},
    [KT_PATH] = {"file", parse_path},
    [KT_STRING] = {"text", parse_string},
};

/* The accepted values of row K as docs/case-file.md writes them in the range column. */
static void range_text(const key_row *K, char *out, size_t cap) {
    const char *in;
    out[0] = 0;
    switch (K->type) {
    case KT_NUMBER:
    case KT_NUMBER_AUTO:
    case KT_INTEGER: numeric_range(K, out, cap, &in); break;
    case KT_DIM: snprintf(out, cap, "2 or 3"); break;
    case KT_WORD: words_text(K->words, "", out, cap); break;
    case KT_YESNO: snprintf(out, cap, "yes or no"); break;
    case KT_PERIODIC: snprintf(out, cap, "lo < hi"); break;
    case KT_BOX: snprintf(out, cap, "hi > lo on every axis"); break;
    case KT_SIDES: words_text("xmin|xmax|ymin|ymax|zmin|zmax|top|none", "", out, cap); break;
    default: break;
    }
    if (K->only_dim) {
        size_t len = strlen(out);
        snprintf(out + len, cap - len, "%s%dD only", len ? ", " : "", K->only_dim);
    }
}

/* ---------------------------------------------------------------- keys */

/* The error for an indented line that would continue a key other than polyline or face. */
static int fail_continuation(ctx *x, int line, const char *name) {
    fail(x, line,
         "[%s] %s: indented line continues the value of '%s', but only polyline and face "
         "lists may continue; remove the indentation",
         x->secname, name, name);
    return -1;
}

/* The row of key `name` in the current section, or -1 after "unknown key" listing the known. */
static int current_key(ctx *x, int line, const char *name) {
    const sec_def *s = x->sec;
    int k = key_index(s, name);
    if (k >= 0) return k;
    char known[300] = "";
    for (int i = 0; i < s->nkeys; i++)
        snprintf(known + strlen(known), sizeof known - strlen(known), "%s%s", i ? ", " : "",
                 s->keys[i].name);
    fail(x, line, "unknown key '%s' in [%s] (known: %s)", name, x->secname, known);
    return -1;
}

/* 0 when no other key of K's group was given to the current object, else -1 after fail(). */
static int need_group_free(ctx *x, int line, const key_row *K) {
    const sec_def *s = x->sec;
    for (int j = 0; j < s->nkeys; j++) {
        const given_key *o = given_slot(x, s, x->idx, j);
        if (s->keys[j].group == K->group && o->line) {
            fail(x, line, "[%s] %s: %s %s has one %s, but %s is set on line %d", x->secname,
                 K->name, strchr("aeiou", s->name[0]) ? "an" : "a", s->name, s->group_name,
                 s->keys[j].name, o->line);
            return -1;
        }
    }
    return 0;
}

/* One "key = value" line (or, cont, a continuation line) of the current object. */
static int set_key(ctx *x, int line, const char *name, const char *value, int cont) {
    int k = current_key(x, line, name);
    if (k < 0) return -1;
    const key_row *K = &x->sec->keys[k];
    char *obj = object_ptr(x->c, x->sec, x->idx);
    given_key *g = given_slot(x, x->sec, x->idx, k);
    if (cont) {
        if (K->type != KT_COORDS) return fail_continuation(x, line, name);
        return parse_coords(x, line, K, value, obj, g);
    }
    if (g->line) {
        fail(x, line, "[%s] %s: set twice (first on line %d)", x->secname, name, g->line);
        return -1;
    }
    if (K->group && need_group_free(x, line, K) < 0) return -1;
    g->line = line;
    if (K->has_flag) *(int *)(obj + K->flag_off) = K->flag_val;
    return key_types[K->type].parse(x, line, K, value, obj, g);
}

static int handler(void *user, const char *section, const char *name, const char *value) {
    (void)section; /* the reader tracks sections itself (inih truncates long names) */
    ctx *x = user;
    if (x->err) return 1;
    x->keys_since_header = 1;
    if (!x->sec) {
        fail(x, x->lineno, "key '%s' before any [section]", name);
        return 0;
    }
    return set_key(x, x->lineno, name, value, x->cont) == 0;
}

/* ---------------------------------------------------------------- defaults */

/* Parses the preset defaults of section s into obj (other fields are left as they are): 0, or
 * -1 after fail() when a table's default text does not parse (a mistake in the table). */
static int apply_presets(ctx *x, const sec_def *s, char *obj) {
    char saved[sizeof x->secname];
    memcpy(saved, x->secname, sizeof saved);
    snprintf(x->secname, sizeof x->secname, "%s", s->name);
    int rc = 0;
    for (int k = 0; k < s->nkeys && rc == 0; k++) {
        const key_row *K = &s->keys[k];
        given_key scratch = {0};
        if (K->def_kind == DEF_PRESET) rc = key_types[K->type].parse(x, 0, K, K->def, obj, &scratch);
    }
    memcpy(x->secname, saved, sizeof saved);
    return rc;
}

/* Zeroes a single or named section object and sets its preset defaults. */
static int reset_object(ctx *x, const sec_def *s, char *obj) {
    memset(obj, 0, s->size);
    return apply_presets(x, s, obj);
}

/* The default gravity of c->dim: -9.81 along the vertical axis, none before dim is known. */
static void default_gravity(case_t *c) {
    c->gravity[0] = c->gravity[1] = c->gravity[2] = 0;
    if (c->dim == 2) c->gravity[1] = -9.81;
    else if (c->dim == 3) c->gravity[2] = -9.81;
}

/* ---------------------------------------------------------------- sections and lines */

/* The section kind called kind[0..len), or NULL. */
static const sec_def *sec_find(const char *kind, size_t len) {
    for (int i = 0; i < NSEC; i++)
        if (strlen(secs[i].name) == len && strncmp(kind, secs[i].name, len) == 0) return &secs[i];
    return NULL;
}

/* Makes object idx of s (named obj, "" for single ones) the current one. */
static void make_current(ctx *x, const sec_def *s, int idx, const char *obj) {
    x->sec = s;
    x->idx = idx;
    if (s->named) snprintf(x->secname, sizeof x->secname, "%s:%s", s->name, obj);
    else snprintf(x->secname, sizeof x->secname, "%s", s->name);
}

/* Enters a single section at its header line: an error if it was seen before. */
static int enter_single(ctx *x, const sec_def *s, int line) {
    int *seen = s->in_case ? &x->in_case_line[s - secs]
                           : (int *)(object_ptr(x->c, s, 0) + s->line_off);
    if (*seen) {
        fail(x, line, "duplicate section [%s] (first on line %d)", s->name, *seen);
        return -1;
    }
    if (!s->in_case && reset_object(x, s, object_ptr(x->c, s, 0)) < 0) return -1;
    *seen = line;
    make_current(x, s, 0, "");
    return 0;
}

/* 0 when obj is a valid object name for [kind:obj], else -1 after fail(). */
static int need_object_name(ctx *x, const sec_def *s, const char *header, const char *obj,
                            int line) {
    if (!obj[0]) {
        fail(x, line, "section [%s] needs a name, e.g. [%s:%s]", header, s->name, s->example);
        return -1;
    }
    if (strlen(obj) >= CASE_NAME_MAX) {
        fail(x, line, "section [%s]: name longer than %d characters", header, CASE_NAME_MAX - 1);
        return -1;
    }
    for (const char *p = obj; *p; p++)
        if (isspace((unsigned char)*p) || *p == '[' || *p == ']') {
            fail(x, line, "section [%s]: a %s name may not contain blanks or brackets", header,
                 s->name);
            return -1;
        }
    return 0;
}

/* Enters a new object [kind:obj] at its header line: an error on a duplicate or one too many. */
static int enter_named(ctx *x, const sec_def *s, const char *obj, int line) {
    int *count = (int *)((char *)x->c + s->count_off);
    for (int i = 0; i < *count; i++) {
        char *o = object_ptr(x->c, s, i);
        if (strcmp(o + s->name_off, obj) == 0) {
            fail(x, line, "duplicate section [%s:%s] (first on line %d)", s->name, obj,
                 *(int *)(o + s->line_off));
            return -1;
        }
    }
    if (*count >= s->max) {
        fail(x, line, "[%s:%s]: too many %s sections (at most %d)", s->name, obj, s->name, s->max);
        return -1;
    }
    int idx = (*count)++;
    char *o = object_ptr(x->c, s, idx);
    if (reset_object(x, s, o) < 0) return -1;
    memcpy(o + s->name_off, obj, strlen(obj) + 1);
    *(int *)(o + s->line_off) = line;
    make_current(x, s, idx, obj);
    return 0;
}

static void fail_unknown_section(ctx *x, const char *name, int line) {
    char known[400] = "";
    for (int i = 0; i < NSEC; i++)
        snprintf(known + strlen(known), sizeof known - strlen(known), "%s%s%s", i ? ", " : "",
                 secs[i].name, secs[i].named ? ":NAME" : "");
    fail(x, line, "unknown section [%s] (known: %s)", name, known);
}

/* A section header [name] (trimmed) at `line`. */
static int enter_section(ctx *x, const char *name, int line) {
    const char *colon = strchr(name, ':');
    const sec_def *s = sec_find(name, colon ? (size_t)(colon - name) : strlen(name));
    if (!s) {
        fail_unknown_section(x, name, line);
        return -1;
    }
    if (!s->named) {
        if (colon) {
            fail(x, line, "section [%s]: [%s] takes no name", name, s->name);
            return -1;
        }
        return enter_single(x, s, line);
    }
    char obj[256];
    trim_copy(obj, sizeof obj, colon ? colon + 1 : "");
    if (need_object_name(x, s, name, obj, line) < 0) return -1;
    return enter_named(x, s, obj, line);
}

/* "name =" or "name :" at the start of s (a key line, not a continuation) */
static int looks_like_key(const char *s) {
    if (!(isalpha((unsigned char)*s) || *s == '_')) return 0;
    while (isalnum((unsigned char)*s) || *s == '_') s++;
    while (*s == ' ' || *s == '\t') s++;
    return *s == '=' || *s == ':';
}

/* A section header line t ("[name]" ...): enters the section; 0, or -1 after fail(). */
static int header_line(ctx *x, char *t, int line) {
    char *q = strchr(t, ']');
    if (!q) return 0; /* without ']' inih reports the line as malformed */
    char *r = q + 1;
    while (isspace((unsigned char)*r)) r++;
    if (*r && *r != ';' && *r != '#') {
        fail(x, line, "malformed section header: text after ']'");
        return -1;
    }
    char name[512];
    size_t n = (size_t)(q - (t + 1));
    if (n >= sizeof name) n = sizeof name - 1;
    memcpy(name, t + 1, n);
    name[n] = 0;
    char trimmed[512];
    trim_copy(trimmed, sizeof trimmed, name);
    if (enter_section(x, trimmed, line) < 0) return -1;
    x->keys_since_header = 0;
    return 0;
}

static char *reader(char *str, int num, void *stream) {
    ctx *x = stream;
    if (x->err) return NULL;
    errno = 0;
    ssize_t len = getline(&x->buf, &x->bufcap, x->f);
    if (len < 0) {
        if (ferror(x->f)) x->read_errno = errno ? errno : EIO;
        return NULL;
    }
    x->lineno++;
    int line = x->lineno;
    char *s = x->buf;
    /* a NUL byte would end the line for inih, and what follows it would be dropped unseen */
    if (strlen(s) != (size_t)len) {
        fail(x, line, "a NUL byte at column %zu (a binary or damaged file?)", strlen(s) + 1);
        return NULL;
    }
    char *t = s;
    if (line == 1 && (unsigned char)t[0] == 0xEF && (unsigned char)t[1] == 0xBB &&
        (unsigned char)t[2] == 0xBF)
        t += 3;
    int indented = *t == ' ' || *t == '\t';
    while (*t == ' ' || *t == '\t' || *t == '\r' || *t == '\n' || *t == '\v' || *t == '\f') t++;
    char *out = s;
    x->cont = 0;
    if (*t == 0 || *t == ';' || *t == '#') {
        /* blank or comment */
    } else if (indented && x->keys_since_header && *t != '[' && !looks_like_key(t)) {
        x->cont = 1; /* inih passes it to the handler as more of the previous key's value */
        /* inih keeps inline comments on continuation lines: cut them here (';' after a blank) */
        for (char *p = t + 1; *p; p++)
            if (*p == ';' && (p[-1] == ' ' || p[-1] == '\t')) {
                p[0] = '\n';
                p[1] = 0;
                len = p + 1 - s;
                break;
            }
    } else {
        out = t; /* a key: de-indented, so that inih does not read it as a continuation */
        if (*t == '[' && header_line(x, t, line) < 0) return NULL;
    }
    size_t outlen = (size_t)len - (size_t)(out - s);
    if (num < 3 || outlen + 1 > (size_t)num) {
        fail(x, line,
             "line too long (%zu characters, at most %d); continue long polyline/face lists on "
             "indented lines",
             outlen, num - 3);
        return NULL;
    }
    memcpy(str, out, outlen + 1);
    return str;
}

/* ---------------------------------------------------------------- checks after the parse */

static const char axis_name[3] = {'x', 'y', 'z'};

static int need_count(ctx *x, const object *o, const char *key, const given_key *r, int want,
                      const char *what) {
    if (r->n == want) return 0;
    fail(x, r->line, "[%s] %s: expected %d numbers (%s) in %dD, got %d", o->name, key, want, what,
         x->c->dim, r->n);
    return -1;
}

/* A box given as 2 dim numbers into lo[3], hi[3] (zero beyond dim), hi > lo on every axis. */
static int split_box(ctx *x, const object *o, const key_row *K, const given_key *r) {
    int d = x->c->dim;
    double *lo = (double *)(o->p + K->off), *hi = (double *)(o->p + K->aux_off);
    if (need_count(x, o, K->name, r, 2 * d, d == 2 ? "x0 y0 x1 y1" : "x0 y0 z0 x1 y1 z1") < 0)
        return -1;
    for (int a = 0; a < 3; a++) {
        lo[a] = a < d ? r->v[a] : 0;
        hi[a] = a < d ? r->v[d + a] : 0;
    }
    for (int a = 0; a < d; a++)
        if (!(hi[a] > lo[a])) {
            fail(x, r->line, "[%s] %s: %c1 must be > %c0, got %c0 = %g, %c1 = %g", o->name,
                 K->name, axis_name[a], axis_name[a], axis_name[a], lo[a], axis_name[a], hi[a]);
            return -1;
        }
    return 0;
}

/* A vector given as dim numbers into v[3] (zero beyond dim). */
static int split_vec(ctx *x, const object *o, const key_row *K, const given_key *r) {
    int d = x->c->dim;
    double *v = (double *)(o->p + K->off);
    if (need_count(x, o, K->name, r, d, d == 2 ? "x y" : "x y z") < 0) return -1;
    for (int a = 0; a < 3; a++) v[a] = a < d ? r->v[a] : 0;
    return 0;
}

/* The error for a key of the other dimension, naming the keys of its group valid in this one. */
static int fail_only_dim(ctx *x, const object *o, const key_row *K, int line) {
    char other[128] = "";
    int n = 0;
    for (int j = 0; K->group && j < o->s->nkeys; j++) {
        const key_row *J = &o->s->keys[j];
        if (J->group != K->group || J == K || (J->only_dim && J->only_dim != x->c->dim)) continue;
        snprintf(other + strlen(other), sizeof other - strlen(other), "%s%s", n++ ? " or " : "; use ",
                 J->name);
    }
    fail(x, line, "[%s] %s: only in %dD (dim = %d%s)", o->name, K->name, K->only_dim, x->c->dim,
         other);
    return -1;
}

/* The hint after "needs KEY = " for a required key of type K. */
static const char *required_hint(const ctx *x, const key_row *K) {
    if (K->type == KT_BOX) return x->c->dim == 2 ? "x0 y0 x1 y1" : "x0 y0 z0 x1 y1 z1";
    if (K->type == KT_PATH) return "FILE";
    return "...";
}

/* The checks of one present object that every table states: required keys, keys of the other
 * dimension, the counts of vectors and boxes (which it then stores). */
static int check_keys(ctx *x, const object *o) {
    for (int k = 0; k < o->s->nkeys; k++) {
        const key_row *K = &o->s->keys[k];
        const given_key *g = given_slot(x, o->s, o->idx, k);
        if (!g->line) {
            if (K->def_kind == DEF_REQUIRED && !o->s->in_case) {
                fail(x, o->line, "[%s] needs %s = %s", o->name, K->name, required_hint(x, K));
                return -1;
            }
            continue;
        }
        if (K->only_dim && K->only_dim != x->c->dim) return fail_only_dim(x, o, K, g->line);
        if (K->type == KT_BOX && split_box(x, o, K, g) < 0) return -1;
        if (K->type == KT_VECTOR && split_vec(x, o, K, g) < 0) return -1;
    }
    return 0;
}

/* The required keys of [domain] ... [run], which need not have a header: all reported at once. */
static int check_case_required(ctx *x) {
    for (const sec_def *s = secs; s < secs + NSEC; s++)
        for (int k = 0; s->in_case && k < s->nkeys; k++)
            if (s->keys[k].def_kind == DEF_REQUIRED && !given_slot(x, s, 0, k)->line)
                fail(x, 0, "missing required key [%s] %s", s->name, s->keys[k].name);
    return x->err ? -1 : 0;
}

static int domain_check(ctx *x, const object *o) {
    if (!given_line(x, o, "outflow")) x->c->outflow = x->c->terrain.line != 0;
    return 0;
}

static int fluid_check(ctx *x, const object *o) {
    if (!given_line(x, o, "gravity")) default_gravity(x->c);
    return 0;
}

/* The numerics a case gets for the keys it does not give: the lab tank's, or on a terrain
 * SPHERA's set for field-scale dam breaks (docs/notes/sphera-chain.md): a larger step (cfl
 * 0.25), more artificial viscosity (alpha 0.1), pressure smoothing only, and reused ray-swept
 * SA terms (almost every particle is near the terrain); and no elastic wall reaction. */
static const struct {
    const char *key;
    size_t off;
    double lab, terrain;
} numerics_by_scene[] = {
    {"cfl", offsetof(case_t, cfl), 0.2, 0.25},
    {"alpha", offsetof(case_t, alpha), 0.02, 0.1},
    {"theta_p", offsetof(case_t, theta_p), 0.2, 0.25},
    {"theta_u", offsetof(case_t, theta_u), 0.2, 0},
    {"boundary_refresh", offsetof(case_t, boundary_refresh), 0, 0.1},
    /* SPHERA's elastic wall reaction: on a terrain it made Malpasset unstable (wall_sa_reaction) */
    {"wall_reaction", offsetof(case_t, wall_reaction), 1, 0},
};
enum { NUMERICS_BY_SCENE = sizeof numerics_by_scene / sizeof numerics_by_scene[0] };

static double *numerics_field(case_t *c, int k) {
    return (double *)((char *)c + numerics_by_scene[k].off);
}

/* The keys [numerics] does not give take the scene's values; those that took a terrain value
 * are listed in c->numerics_note for the solver's log. */
static int numerics_check(ctx *x, const object *o) {
    case_t *c = x->c;
    int terrain = c->terrain.line != 0;
    size_t len = 0;
    c->numerics_note[0] = 0;
    for (int k = 0; k < NUMERICS_BY_SCENE; k++) {
        if (given_line(x, o, numerics_by_scene[k].key)) continue;
        *numerics_field(c, k) = terrain ? numerics_by_scene[k].terrain : numerics_by_scene[k].lab;
        if (terrain && len < sizeof c->numerics_note)
            len += snprintf(c->numerics_note + len, sizeof c->numerics_note - len, "%s%s %g",
                            len ? ", " : "", numerics_by_scene[k].key,
                            numerics_by_scene[k].terrain);
    }
    return 0;
}

static int run_check(ctx *x, const object *o) {
    case_t *c = x->c;
    if (!given_line(x, o, "output_interval")) c->output_interval = c->t_end / 20;
    if (!given_line(x, o, "checkpoint_interval")) c->checkpoint_interval = c->output_interval;
    if (!given_line(x, o, "flow_interval")) c->flow_interval = c->output_interval / 10;
    return 0;
}

/* A wall's shape is given and its count fits it (polyline: x y pairs, at least 2 points; face: 3
 * or 4 vertices). */
static int wall_shape_check(ctx *x, const object *o) {
    const case_wall *w = (const case_wall *)o->p;
    int d = x->c->dim;
    if (!given_line(x, o, "polyline") && !given_line(x, o, "box") && !given_line(x, o, "face")) {
        fail(x, w->line, "[%s] needs a shape: %s", o->name,
             d == 2 ? "polyline = x y x y ... or box = x0 y0 x1 y1"
                    : "box = x0 y0 z0 x1 y1 z1 or face = x y z  x y z  x y z [x y z]");
        return -1;
    }
    if (w->shape == CASE_WALL_POLYLINE) {
        int ln = given_line(x, o, "polyline");
        if (w->ncoords % 2) {
            fail(x, ln, "[%s] polyline: expected x y pairs, got an odd count of %d numbers",
                 o->name, w->ncoords);
            return -1;
        }
        if (w->ncoords < 4) {
            fail(x, ln, "[%s] polyline: needs at least 2 points, got %d", o->name, w->ncoords / 2);
            return -1;
        }
    } else if (w->shape == CASE_WALL_FACE && w->ncoords != 9 && w->ncoords != 12) {
        fail(x, given_line(x, o, "face"),
             "[%s] face: expected 3 or 4 vertices (9 or 12 numbers), got %d numbers", o->name,
             w->ncoords);
        return -1;
    }
    return 0;
}

/* The open sides: only for a box, z sides only in 3D, 'top' resolved; by default the top. */
static int wall_open_check(ctx *x, const object *o) {
    case_wall *w = (case_wall *)o->p;
    int d = x->c->dim, top = d == 2 ? CASE_OPEN_YMAX : CASE_OPEN_ZMAX;
    int ln = given_line(x, o, "open");
    if (!ln) {
        w->open = w->shape == CASE_WALL_BOX ? top : 0;
        return 0;
    }
    if (w->shape != CASE_WALL_BOX) {
        fail(x, ln, "[%s] open: only for box walls", o->name);
        return -1;
    }
    if (d == 2 && (w->open & (CASE_OPEN_ZMIN | CASE_OPEN_ZMAX))) {
        fail(x, ln, "[%s] open: zmin/zmax only in 3D", o->name);
        return -1;
    }
    if (w->open & OPEN_TOP) w->open = (w->open & ~OPEN_TOP) | top;
    return 0;
}

/* A wall whose shape, coordinates and open sides repeat an earlier wall's: its faces would be
 * there twice and double every boundary term near them (the front moved). */
static int wall_repeat_check(ctx *x, const object *o) {
    const case_wall *w = (const case_wall *)o->p;
    for (int k = 0; k < o->idx; k++) {
        const case_wall *e = &x->c->walls[k];
        if (e->shape != w->shape || e->ncoords != w->ncoords || e->open != w->open ||
            memcmp(e->coords, w->coords, (size_t)w->ncoords * sizeof *w->coords) ||
            memcmp(e->box_lo, w->box_lo, sizeof w->box_lo) ||
            memcmp(e->box_hi, w->box_hi, sizeof w->box_hi))
            continue;
        fail(x, o->line, "[%s] repeats [wall:%s] (line %d): the same faces twice would double "
             "their wall terms", o->name, e->name, e->line);
        return -1;
    }
    return 0;
}

static int wall_check(ctx *x, const object *o) {
    if (wall_shape_check(x, o) < 0 || wall_open_check(x, o) < 0) return -1;
    return wall_repeat_check(x, o);
}

/* A structure with the same mesh, position, rotation and scale as an earlier one. */
static int structure_check(ctx *x, const object *o) {
    const case_structure *m = (const case_structure *)o->p;
    for (int k = 0; k < o->idx; k++) {
        const case_structure *e = &x->c->structures[k];
        if (strcmp(e->mesh, m->mesh) || memcmp(e->position, m->position, sizeof m->position) ||
            e->rotation != m->rotation || e->scale != m->scale)
            continue;
        fail(x, o->line, "[%s] repeats [structure:%s] (line %d): the same faces twice would "
             "double their wall terms", o->name, e->name, e->line);
        return -1;
    }
    return 0;
}

static int block_check(ctx *x, const object *o) {
    case_block *b = (case_block *)o->p;
    if (!given_line(x, o, "level")) b->level = b->hi[case_vertical(x->c)];
    return 0;
}

/* The header line of the last georeferenced object that needs a [terrain], 0 if none. */
static int last_terrain_user(ctx *x) {
    int line = 0;
    for (const sec_def *s = secs; s < secs + NSEC; s++)
        for (int i = 0; s->needs_terrain && i < object_count(x->c, s); i++) {
            object o;
            object_at(x, s, i, &o);
            if (o.line) line = o.line;
        }
    return line;
}

/* A terrain study: [terrain] present when another georeferenced section is, 3D, a valid clip. */
static int terrain_check(ctx *x, const object *o) {
    (void)o;
    case_t *c = x->c;
    const case_terrain *t = &c->terrain;
    int user = last_terrain_user(x);
    if (user && !t->line) {
        fail(x, user, "this section needs a [terrain] section (dem = FILE)");
        return -1;
    }
    if (t->line && c->dim != 3) {
        fail(x, t->line, "[terrain]: a terrain study is 3D; set [domain] dim = 3");
        return -1;
    }
    if (t->has_clip && !(t->clip[2] > t->clip[0] && t->clip[3] > t->clip[1])) {
        fail(x, t->line, "[terrain] clip: expected xmin ymin xmax ymax with xmax > xmin and "
                         "ymax > ymin");
        return -1;
    }
    return 0;
}

static int perimeter_check(ctx *x, const object *o) {
    (void)o;
    if (x->c->perimeter.wall_height <= 0) x->c->perimeter.wall_height = 10 * x->c->dx;
    return 0;
}

static int water_check(ctx *x, const object *o) {
    const case_water *w = (const case_water *)o->p;
    if (w->bathymetry == CASE_BATHY_THALWEG && !w->has_thalweg) {
        fail(x, w->line, "[%s] bathymetry = thalweg needs thalweg = x0 y0 x1 y1 (from the dam toe "
                         "to the most upstream point of the lake)", o->name);
        return -1;
    }
    if (w->volume > 0 && w->bathymetry != CASE_BATHY_THALWEG) {
        fail(x, w->line, "[%s] volume: only with bathymetry = thalweg", o->name);
        return -1;
    }
    return 0;
}

static int outputs_check(ctx *x, const object *o) {
    (void)o;
    case_t *c = x->c;
    if (!(c->outputs.grid_interval > 0)) c->outputs.grid_interval = c->output_interval;
    if (!(c->outputs.monitor_interval > 0))
        c->outputs.monitor_interval = fmin(1, c->output_interval / 10);
    return 0;
}

/* An inlet's or outlet's section: 2D a segment (4 numbers), 3D 3 or more vertices (x y z each). */
static int section_count_check(ctx *x, const object *o, int ncoords) {
    int d = x->c->dim, ln = given_line(x, o, "section");
    if (d == 2 && ncoords != 4) {
        fail(x, ln, "[%s] section: expected a segment x0 y0 x1 y1 (4 numbers) in 2D, got %d",
             o->name, ncoords);
        return -1;
    }
    if (d == 3 && (ncoords % 3 || ncoords < 9)) {
        fail(x, ln, "[%s] section: expected 3 or more vertices x y z (a multiple of 3 numbers, "
                    "at least 9) in 3D, got %d", o->name, ncoords);
        return -1;
    }
    return 0;
}

/* An inlet: its section's count, and one law (discharge = FILE or velocity = v). */
static int inlet_check(ctx *x, const object *o) {
    const case_inlet *in = (const case_inlet *)o->p;
    if (section_count_check(x, o, in->ncoords) < 0) return -1;
    if (!in->law) {
        fail(x, in->line, "[%s] needs a law: discharge = FILE (a hydrograph) or velocity = v",
             o->name);
        return -1;
    }
    return 0;
}

static int outlet_check(ctx *x, const object *o) {
    return section_count_check(x, o, ((const case_outlet *)o->p)->ncoords);
}

/* Once the file is read: the required keys of the case, then every table's own checks for each
 * present object, then each section's cross-key checks and derived defaults, in table order. */
static int finish(ctx *x) {
    if (check_case_required(x) < 0) return -1;
    for (const sec_def *s = secs; s < secs + NSEC; s++)
        for (int i = 0; i < object_count(x->c, s); i++) {
            object o;
            object_at(x, s, i, &o);
            if ((o.line || s->in_case) && check_keys(x, &o) < 0) return -1;
        }
    for (const sec_def *s = secs; s < secs + NSEC; s++)
        for (int i = 0; s->check && i < object_count(x->c, s); i++) {
            object o;
            object_at(x, s, i, &o);
            if (s->check(x, &o) < 0) return -1;
        }
    return 0;
}

/* text of line `n` of the file, trimmed, for a malformed-line message */
static void line_text(const char *path, int n, char *out, size_t cap) {
    out[0] = 0;
    FILE *f = fopen(path, "r");
    if (!f) return;
    char *buf = NULL;
    size_t bc = 0;
    for (int i = 1; getline(&buf, &bc, f) >= 0; i++)
        if (i == n) {
            trim_copy(out, cap, buf);
            break;
        }
    free(buf);
    fclose(f);
}

/* ---------------------------------------------------------------- public */

void case_defaults(case_t *c) {
    memset(c, 0, sizeof *c);
    ctx x = {.c = c};
    for (const sec_def *s = secs; s < secs + NSEC; s++) {
        if (s->named) continue;
        if (s->in_case ? apply_presets(&x, s, (char *)c) : reset_object(&x, s, object_ptr(c, s, 0)))
            break;
    }
    for (int k = 0; k < NUMERICS_BY_SCENE; k++) *numerics_field(c, k) = numerics_by_scene[k].lab;
    if (x.err) log_error("%s (a default in the key table of common/case.c)", x.msg);
}

void case_set_dim(case_t *c, int dim) {
    c->dim = dim;
    default_gravity(c);
}

/* Reports the first problem of a parse that ini_parse_stream() ended with `ret`; 0 if none. */
static int parse_result(ctx *x, const char *path, int ret) {
    if (ret == -2) {
        log_error("%s: out of memory while parsing", path);
    } else if (ret > 0 && (!x->err || ret < x->err_line)) {
        char t[100];
        line_text(path, ret, t, sizeof t);
        if (t[0] == '[')
            log_error("%s:%d: malformed section header '%s' (expected '[name]')", path, ret, t);
        else
            log_error("%s:%d: malformed line '%s' (expected 'key = value', '[section]' or a "
                      "comment)",
                      path, ret, t);
    } else if (x->err) {
        log_error("%s", x->msg);
    } else if (x->read_errno) {
        log_error("%s: cannot read case file: %s", path, strerror(x->read_errno));
    } else if (ret != 0) {
        log_error("%s: cannot parse (inih returned %d)", path, ret);
    } else if (finish(x) < 0) {
        log_error("%s", x->msg);
    } else {
        return 0;
    }
    return -1;
}

int case_load(const char *path, case_t *c) {
    case_defaults(c);
    if (!path || strlen(path) >= sizeof c->path) {
        log_error("%s: case file path too long", path ? path : "(null)");
        return -1;
    }
    snprintf(c->path, sizeof c->path, "%s", path);
    ctx *x = calloc(1, sizeof *x);
    given_key *given = calloc(given_slots(), sizeof *given);
    if (!x || !given) {
        log_error("%s: out of memory", path);
        free(x);
        free(given);
        return -1;
    }
    x->c = c;
    x->given = given;
    x->f = fopen(path, "r");
    if (!x->f) {
        log_error("%s: cannot open case file: %s", path, strerror(errno));
        free(x);
        free(given);
        return -1;
    }
    int ret = ini_parse_stream(reader, x, handler, x);
    fclose(x->f);
    free(x->buf);
    int rc = parse_result(x, path, ret);
    free(x);
    free(given);
    return rc;
}

int case_key_info_at(int i, case_key_info *info) {
    if (i < 0) return -1;
    for (const sec_def *s = secs; s < secs + NSEC; s++) {
        if (i >= s->nkeys) {
            i -= s->nkeys;
            continue;
        }
        const key_row *K = &s->keys[i];
        info->section = s->name;
        info->named = s->named;
        info->key = K->name;
        info->type = key_types[K->type].name;
        info->def = K->def;
        range_text(K, info->range, sizeof info->range);
        info->meaning = K->meaning;
        return 0;
    }
    return -1;
}

double case_sound_speed(const case_t *c) {
    if (c->c0 > 0) return c->c0;
    int d = c->dim, vert = case_vertical(c);
    double g = 0, hmax = 0, vmax = 0;
    for (int a = 0; a < d; a++) g += c->gravity[a] * c->gravity[a];
    g = sqrt(g);
    for (int i = 0; i < c->nblocks; i++) {
        const case_block *b = &c->blocks[i];
        double h = b->level - b->lo[vert];
        if (h > hmax) hmax = h;
        double v = 0;
        for (int a = 0; a < d; a++) v += b->velocity[a] * b->velocity[a];
        if (sqrt(v) > vmax) vmax = sqrt(v);
    }
    if (c->water_column > hmax) hmax = c->water_column;
    for (int i = 0; i < c->ninlets; i++) {
        const case_inlet *in = &c->inlets[i];
        double lo = INFINITY, hi = -INFINITY;
        for (int k = vert; k < in->ncoords; k += d) {
            lo = fmin(lo, in->coords[k]);
            hi = fmax(hi, in->coords[k]);
        }
        double h = (in->has_level ? in->level : hi) - lo;
        if (h > hmax) hmax = h;
        if (in->velocity > vmax) vmax = in->velocity;
    }
    for (int i = 0; i < c->nwalls; i++) {
        double v = 0;
        for (int a = 0; a < d; a++) v += c->walls[i].velocity[a] * c->walls[i].velocity[a];
        if (sqrt(v) > vmax) vmax = sqrt(v);
    }
    double cg = 10 * sqrt(2 * g * hmax), cv = 10 * vmax;
    double c0 = cg > cv ? cg : cv;
    if (!(c0 > 0)) {
        log_error("%s: [fluid] c0: cannot be 'auto' without gravity or flow; set it", c->path);
        return -1;
    }
    return c0;
}
