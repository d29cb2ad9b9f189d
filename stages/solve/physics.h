/* physics: the solver's physics variants, one row each (phys_variants[] in physics.c).
 *
 * A variant is one choice in a family. The kernel, the integrator and the equation of state are
 * picked by a word of the case file ([numerics] kernel, [numerics] integrator, [fluid] eos): one
 * row per word, and exactly one row of each of these families is picked. The viscosities
 * (Monaghan's artificial one, Morris's laminar one), the density diffusion (delta-SPH) and the
 * wall drag are terms that are on or off: a row is on when its coefficient is > 0, and a family
 * with no row on is inviscid, or without diffusion. A row holds
 *   - its name as the case file spells it (a word family's word) and the case keys it owns (their
 *     rows, with range, default and meaning, are in common/case.c's key tables and
 *     docs/case-file.md; tests/unit/test_physics.c checks that they exist and that a word
 *     family's words are its rows' names, in order);
 *   - what it selects: a word family's value (enum kern_type, case_integrator, case_eos), an
 *     on/off row's coefficient (in case_t and sol_params) and the pair loop's PH_ bit, an
 *     integrator's step;
 *   - its check at set-up (consistency beyond the key's range; error or warning text) and its part
 *     of the set-up's log line.
 * phys_setup() reads the rows: it copies each family's case key into the parameters, picks the
 * word families' rows (s->par.pick), sets the PH_ bits of the rows that are on (s->par.ph), runs
 * the checks of the picked and the on rows and gives their log text. The hot loops read only
 * s->par: the pair loop picks its specialisation from s->par.ph and the kernel
 * (interact_passes), the boundary terms from the pass's bits, the step from s->par.pick. */
#ifndef SPATE_PHYSICS_H
#define SPATE_PHYSICS_H

#include <stddef.h>

/* The pair loop's physics bits, above the pass kinds (SOL_MOMENTUM, SOL_CONTINUITY,
 * SOL_SMOOTHING in solver.h): a pass is compiled for the bits it is given and leaves out the
 * arithmetic of the others (interact.c), and the boundary terms follow the same bits
 * (wall_sa_inline.h). Each on/off row of phys_variants[] names its bit. The leapfrog's passes
 * come in every combination; the other integrators' combined passes carry PH_ALL and look at
 * the coefficients. PH_VIS is the visibility mask behind thin walls (visibility.h), set per
 * evaluation, not by a variant. */
enum { PH_NU = 8, PH_ALPHA = 16, PH_DELTA = 32, PH_ALL = PH_NU | PH_ALPHA | PH_DELTA };
enum { PH_VIS = 64 };

enum phys_family {
    PHYS_KERNEL,     /* [numerics] kernel: a word */
    PHYS_INTEGRATOR, /* [numerics] integrator: a word */
    PHYS_EOS,        /* [fluid] eos: a word */
    PHYS_VISCOSITY,  /* on/off rows: Monaghan, Morris */
    PHYS_DIFFUSION,  /* on/off rows: delta-SPH */
    PHYS_WALL_LAW,   /* on/off rows: the wall drag */
    PHYS_FAMILIES
};

/* phys_variant.word of an on/off row */
#define PHYS_ONOFF (-1)

struct solver;

typedef struct phys_variant {
    int family;             /* enum phys_family */
    const char *name;       /* a word family's word in the case file; an on/off row's name */
    int word;               /* a word family: the key's value that picks this row (the word's
                               index among the key's words); PHYS_ONOFF for an on/off row */
    const char *keys;       /* the case keys it owns: "[section] key, key" */
    size_t case_at, par_at; /* an on/off row: its coefficient, a double in case_t and in
                               sol_params; on when > 0 */
    int ph;                 /* the PH_ bit it turns on in the pair loop (0: none) */
    const char *log;        /* its part of the set-up's log line; an on/off row's is a printf
                               format of its coefficient */
    /* NULL, or the check at set-up: 0 (it may warn), or -1 after log_error */
    int (*check)(const struct solver *s, const struct phys_variant *v);
    /* NULL, or the parameters it derives at set-up (a kernel's constants) */
    void (*init)(struct solver *s, const struct phys_variant *v);
    /* an integrator: its step after the sort and the boundary terms (integrate.c), and the
     * largest cfl the stress bench measured stable, with what goes wrong above it (its check's
     * warning) */
    int (*step)(struct solver *s);
    double cfl_max;
    const char *above;
} phys_variant;

/* The families: a word family's key (an int in case_t, copied to the int at par_at in
 * sol_params), or an on/off family's log text when none of its rows is on. */
typedef struct {
    const char *name;       /* "kernel", "viscosity", ... */
    int word;               /* 1: a word family */
    const char *key;        /* a word family: its key, "[section] key" */
    size_t case_at, par_at; /* a word family: the key's value in case_t and sol_params */
    const char *none;       /* an on/off family: its log text with no row on (NULL: none) */
} phys_family_def;

extern const phys_variant phys_variants[];
extern const int phys_nvariants;
extern const phys_family_def phys_families[PHYS_FAMILIES];

/* Reads the rows for the case in s->cs (after sol_setup has set dim, h, c0, cfl, cv, dt_min):
 * the parameters they own, s->par.pick, s->par.ph, the checks. 0, or -1 after log_error. */
int phys_setup(struct solver *s);
/* The picked and the on rows' log text, joined by ", " into buf (after phys_setup). */
void phys_describe(const struct solver *s, char *buf, size_t cap);
/* Is row v the picked row of its word family, or an on/off row that is on (after phys_setup)? */
int phys_active(const struct solver *s, const phys_variant *v);

#endif
