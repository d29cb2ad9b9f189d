/* Test helper of tests/stage/solve_bad_particles.sh: copies a particle file with one value
 * changed, to make the bad inputs spate-solve must refuse.
 *   solve_editpart IN OUT FIELD INDEX VALUE
 * FIELD: x y z vx vy vz rho p mass (VALUE a number, nan and inf allowed) or id (an integer).
 * Exit 0 written, 1 an error (named), 2 bad usage. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "h5f.h"
#include "log.h"
#include "part.h"

/* the double array of field name in ps, NULL when there is none by that name */
static double *editpart_field(part_set *ps, const char *name) {
    static const char *const axes[3] = {"x", "y", "z"}, *const vel[3] = {"vx", "vy", "vz"};
    for (int a = 0; a < ps->dim; a++) {
        if (!strcmp(name, axes[a])) return ps->x[a];
        if (!strcmp(name, vel[a])) return ps->v[a];
    }
    if (!strcmp(name, "rho")) return ps->rho;
    if (!strcmp(name, "p")) return ps->p;
    if (!strcmp(name, "mass")) return ps->mass;
    return NULL;
}

int main(int argc, char **argv) {
    if (argc != 6) {
        fprintf(stderr, "usage: solve_editpart IN OUT FIELD INDEX VALUE\n");
        return 2;
    }
    log_init("solve_editpart");
    part_set ps;
    if (part_read_file(argv[1], &ps)) return 1;
    long i = strtol(argv[4], NULL, 10);
    if (i < 0 || (size_t)i >= ps.n) {
        fprintf(stderr, "solve_editpart: index %ld outside 0 .. %zu\n", i, ps.n - 1);
        return 1;
    }
    double *f = editpart_field(&ps, argv[3]);
    if (f) f[i] = strtod(argv[5], NULL);
    else if (!strcmp(argv[3], "id")) ps.id[i] = (int32_t)strtol(argv[5], NULL, 10);
    else {
        fprintf(stderr, "solve_editpart: no field '%s'\n", argv[3]);
        return 2;
    }
    h5f_meta meta = {"", {0, 0, 0}, "case = edited\n"};
    int rc = part_write_file(argv[2], &ps, &meta);
    part_free(&ps);
    return rc ? 1 : 0;
}
