/* The physics variants of the solver, one row each (physics.h describes a row), and their
 * set-up: the parameters they own, the picked rows, the pair loop's bits, the checks and the log
 * text. A new variant is a row here (and its case key in common/case.c, its docs row, its code
 * where it acts: docs/architecture.md, "Adding a physics option"). */
#include <stdio.h>
#include <string.h>

#include "log.h"
#include "solver.h"

/* an on/off row's coefficient: the same field in case_t and sol_params */
#define COEF(field) .case_at = offsetof(case_t, field), .par_at = offsetof(sol_params, field)

/* A kernel's constants (common/kernel.h: the normalisation, 1/h, R). */
static void kernel_init(solver *s, const phys_variant *v) {
    kern_init(&s->par.k, v->word, s->par.dim, s->par.h);
}

/* An integrator: a cfl above the largest the stress bench measured stable gets a warning. */
static int check_cfl(const solver *s, const phys_variant *v) {
    if (s->par.cfl > v->cfl_max)
        log_warn("%s: [numerics] integrator = %s: cfl %.3g is above %.4g, its measured "
                 "stability limit (%s)",
                 s->case_path, v->name, s->par.cfl, v->cfl_max, v->above);
    return 0;
}

/* Morris: the viscous limit of the step (eq. 5.2) below dt_min would stop the run at its first
 * step; say so now, and why. */
static int check_viscous_dt(const solver *s, const phys_variant *v) {
    (void)v;
    double dt = s->par.cv * 2 * s->par.h * s->par.h / s->par.nu;
    if (dt < s->par.dt_min) {
        log_error("%s: [fluid] nu = %g: the viscous time step cv 2 h^2 / nu = %.3g s is below "
                  "[numerics] dt_min = %.3g s",
                  s->case_path, s->par.nu, dt, s->par.dt_min);
        return -1;
    }
    return 0;
}

/* The rows. A word family's rows are in the order of its key's words in common/case.c (the
 * word's index is the value: tests/unit/test_physics.c checks it). */
const phys_variant phys_variants[] = {
    /* [numerics] kernel (enum kern_type; the formulas in common/kernel.h) */
    {PHYS_KERNEL, "cubic", KERN_CUBIC, "[numerics] kernel", .log = "cubic kernel",
     .init = kernel_init},
    {PHYS_KERNEL, "wendland", KERN_WENDLAND, "[numerics] kernel", .log = "Wendland kernel",
     .init = kernel_init},
    /* [numerics] integrator (enum case_integrator; the steps in integrate.c). The largest cfl
     * measured stable by the stress bench (bench/cases/60_stress.sh: the still tank / the dam
     * break: euler 0.0375 / 0.075, heun 0.4 / 0.45, leapfrog 0.8 / 0.85). */
    {PHYS_INTEGRATOR, "leapfrog", CASE_INT_LEAPFROG, "[numerics] integrator, cfl",
     .log = "leapfrog", .check = check_cfl, .step = integrate_leapfrog, .cfl_max = 0.8,
     .above = "the 2D still tank goes wrong at 0.85"},
    {PHYS_INTEGRATOR, "euler", CASE_INT_EULER, "[numerics] integrator, cfl", .log = "euler",
     .check = check_cfl, .step = integrate_euler, .cfl_max = 0.0375,
     .above = "the 2D still tank goes wrong at 0.05, the dam break at 0.1"},
    {PHYS_INTEGRATOR, "heun", CASE_INT_HEUN, "[numerics] integrator, cfl", .log = "heun",
     .check = check_cfl, .step = integrate_heun, .cfl_max = 0.4,
     .above = "the 2D still tank goes wrong at 0.45"},
    /* [fluid] eos (enum case_eos; sol_eos_p_t and sol_eos_rho_t in solver.h) */
    {PHYS_EOS, "linear", CASE_EOS_LINEAR, "[fluid] eos, c0", .log = "linear EOS"},
    {PHYS_EOS, "tait", CASE_EOS_TAIT, "[fluid] eos, c0", .log = "Tait EOS"},
    /* viscosity: Monaghan's artificial viscosity in the pair loop (and its equivalent laminar
     * viscosity at the walls, wall_sa.c), Morris's laminar viscosity (and its viscous limit of
     * the time step, integrate_dt) */
    {PHYS_VISCOSITY, "monaghan", PHYS_ONOFF, "[numerics] alpha", COEF(alpha), PH_ALPHA,
     .log = "Monaghan viscosity alpha %g"},
    {PHYS_VISCOSITY, "morris", PHYS_ONOFF, "[fluid] nu, [numerics] cv", COEF(nu), PH_NU,
     .log = "Morris viscosity nu %g m2/s", .check = check_viscous_dt},
    /* density diffusion: delta-SPH (Fourtakas 2019) in the continuity pass */
    {PHYS_DIFFUSION, "delta-sph", PHYS_ONOFF, "[numerics] delta", COEF(delta), PH_DELTA,
     .log = "delta-SPH diffusion delta %g"},
    /* wall laws: the quadratic wall drag, a term of the boundary method (SA-SPH: wall_sa_drag).
     * Manning's bed roughness is bed.c's: it is on with [fluid] manning or the scene's map, and
     * logs its own line. */
    {PHYS_WALL_LAW, "wall-drag", PHYS_ONOFF, "[fluid] wall_drag", COEF(wall_drag), 0,
     .log = "wall drag C_f %g"},
    /* SPHERA's elastic reaction of a face on a particle closer than dx/4 that approaches it
     * (Di Monaco et al. 2011; wall_sa_reaction) */
    {PHYS_WALL_LAW, "wall-reaction", PHYS_ONOFF, "[numerics] wall_reaction", COEF(wall_reaction),
     0, .log = "elastic wall reaction x%g"},
};
const int phys_nvariants = sizeof phys_variants / sizeof phys_variants[0];

const phys_family_def phys_families[PHYS_FAMILIES] = {
    [PHYS_KERNEL] = {"kernel", 1, "[numerics] kernel", offsetof(case_t, kernel),
                     offsetof(sol_params, k.type), NULL},
    [PHYS_INTEGRATOR] = {"integrator", 1, "[numerics] integrator", offsetof(case_t, integrator),
                         offsetof(sol_params, integrator), NULL},
    [PHYS_EOS] = {"eos", 1, "[fluid] eos", offsetof(case_t, eos), offsetof(sol_params, eos),
                  NULL},
    [PHYS_VISCOSITY] = {"viscosity", 0, NULL, 0, 0, "inviscid"},
    [PHYS_DIFFUSION] = {"density diffusion", 0, NULL, 0, 0, "no density diffusion"},
    [PHYS_WALL_LAW] = {"wall law", 0, NULL, 0, 0, NULL},
};

static double phys_coef(const solver *s, const phys_variant *v) {
    return *(const double *)((const char *)&s->par + v->par_at);
}

int phys_active(const solver *s, const phys_variant *v) {
    if (v->word == PHYS_ONOFF) return phys_coef(s, v) > 0;
    return s->par.pick[v->family] == v;
}

int phys_setup(solver *s) {
    const char *c = (const char *)&s->cs;
    char *p = (char *)&s->par;
    for (int f = 0; f < PHYS_FAMILIES; f++) {
        const phys_family_def *fd = &phys_families[f];
        s->par.pick[f] = NULL;
        if (!fd->word) continue;
        int w = *(const int *)(c + fd->case_at);
        *(int *)(p + fd->par_at) = w;
        for (int k = 0; k < phys_nvariants; k++)
            if (phys_variants[k].family == f && phys_variants[k].word == w)
                s->par.pick[f] = &phys_variants[k];
        if (!s->par.pick[f]) {
            log_error("%s: %s = %d has no row in the physics table", s->case_path, fd->key, w);
            return -1;
        }
    }
    s->par.ph = 0;
    for (int k = 0; k < phys_nvariants; k++) {
        const phys_variant *v = &phys_variants[k];
        if (v->word != PHYS_ONOFF) continue;
        *(double *)(p + v->par_at) = *(const double *)(c + v->case_at);
        if (phys_active(s, v)) s->par.ph |= v->ph;
    }
    for (int k = 0; k < phys_nvariants; k++)
        if (phys_variants[k].init && phys_active(s, &phys_variants[k]))
            phys_variants[k].init(s, &phys_variants[k]);
    for (int k = 0; k < phys_nvariants; k++)
        if (phys_variants[k].check && phys_active(s, &phys_variants[k]) &&
            phys_variants[k].check(s, &phys_variants[k]))
            return -1;
    return 0;
}

void phys_describe(const solver *s, char *buf, size_t cap) {
    size_t len = 0;
    buf[0] = 0;
    for (int f = 0; f < PHYS_FAMILIES; f++) {
        int any = 0;
        for (int k = 0; k < phys_nvariants; k++) {
            const phys_variant *v = &phys_variants[k];
            if (v->family != f || !phys_active(s, v)) continue;
            char one[128];
            if (v->word == PHYS_ONOFF) snprintf(one, sizeof one, v->log, phys_coef(s, v));
            else snprintf(one, sizeof one, "%s", v->log);
            if (len < cap) len += snprintf(buf + len, cap - len, "%s%s", len ? ", " : "", one);
            any = 1;
        }
        if (!any && phys_families[f].none && len < cap)
            len += snprintf(buf + len, cap - len, "%s%s", len ? ", " : "", phys_families[f].none);
    }
}
