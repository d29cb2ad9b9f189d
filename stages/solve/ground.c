/* ground: the fluid particles that lie below the terrain of a terrain study, counted at every
 * snapshot. The terrain's SA faces and the frontier guard (wall_move) keep the water above the
 * ground; a particle whose centre is under the terrain surface has gone through it. The check
 * reads the surface spate-perimeter built over s->terrain (ter_surface_z: the same triangles),
 * reports each
 * snapshot that holds such particles (how many, the deepest: where on the map and how deep)
 * and writes the run's totals to summary.txt. Outside the terrain grid and over NODATA there is
 * no surface, and nothing is counted. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "log.h"
#include "solver.h"
#include "terrain.h"

struct ground_state {
    long max_below;     /* the most particles below the terrain in one snapshot */
    long snapshots;     /* snapshots that held any */
    double first_t;     /* the first such snapshot's time (NaN: none) */
};

int ground_setup(solver *s) {
    if (!s->terrain) return 0;
    struct ground_state *g = calloc(1, sizeof *g);
    if (!g) {
        log_error("out of memory");
        return -1;
    }
    s->ground = g;
    g->first_t = NAN;
    return 0;
}

/* How far below the terrain surface particle i is (m; <= 0 or NaN: not below). */
static double ground_depth_below(const ter_grid *t, const part_set *ps, size_t i) {
    const double *o = t->origin;
    double zs = ter_surface_z(t, ps->x[0][i] + o[0], ps->x[1][i] + o[1]);
    return zs - (ps->x[2][i] + o[2]);
}

void ground_check(solver *s) {
    struct ground_state *g = s->ground;
    if (!g) return;
    const part_set *ps = &s->ps;
    long below = 0;
    size_t worst = 0;
    double deepest = 0;
    for (size_t i = 0; i < ps->n; i++) {
        if (ps->kind[i] != PART_FLUID) continue;
        double d = ground_depth_below(s->terrain, ps, i);
        if (!(d > 0)) continue;
        below++;
        if (d > deepest) {
            deepest = d;
            worst = i;
        }
    }
    if (below == 0) return;
    if (g->snapshots == 0) g->first_t = s->t;
    g->snapshots++;
    if (below > g->max_below) g->max_below = below;
    const double *o = s->terrain->origin;
    log_warn("t = %.6g s: %ld particle%s below the terrain; the deepest, particle %d, %.3g m "
             "under the surface at map (%.2f, %.2f)",
             s->t, below, below == 1 ? "" : "s", ps->id[worst], deepest,
             ps->x[0][worst] + o[0], ps->x[1][worst] + o[1]);
}

void ground_summary(const solver *s, FILE *f) {
    const struct ground_state *g = s->ground;
    if (!g) return;
    if (!f) {
        if (g->snapshots)
            log_warn("particles below the terrain in %ld snapshots from t = %.6g s (at most %ld "
                     "at once)",
                     g->snapshots, g->first_t, g->max_below);
        return;
    }
    fprintf(f, "below_terrain_max = %ld\nbelow_terrain_snapshots = %ld\nbelow_terrain_first_t = %.9g\n",
            g->max_below, g->snapshots, g->snapshots ? g->first_t : -1.0);
}

void ground_free(solver *s) {
    free(s->ground);
    s->ground = NULL;
}
