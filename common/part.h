/* particles: the particle set, struct of arrays, and its HDF5 file (kind "particles", also the
 * body of "snapshot" and "checkpoint" files written by the solver).
 *
 * Layout in the file (schema_version 1): group /particles with one 1D dataset per field:
 *   x y z (m, local coordinates), vx vy vz (m/s), rho (kg/m3), p (Pa), mass (kg),
 *   id (int32, stable particle number), kind (uint8, PART_KIND_*)
 * and attributes on /particles: dim (int64), dx (double, m), h (double, m), count (int64).
 * In 2D z and vz are written as zeros so ParaView shows a plane. */
#ifndef SPATE_PARTICLES_H
#define SPATE_PARTICLES_H

#include <stddef.h>
#include <stdint.h>

#include "h5f.h"

#define PART_SCHEMA_VERSION 1

enum part_kind { PART_FLUID = 0 };

typedef struct {
    int dim;            /* 2 or 3 */
    size_t n, cap;      /* count and allocated capacity */
    double dx, h;       /* spacing and smoothing length (m) */
    double *x[3];       /* positions (m); x[2] unused (NULL) in 2D */
    double *v[3];       /* velocities (m/s) */
    double *rho;        /* density (kg/m3) */
    double *p;          /* pressure (Pa) */
    double *mass;       /* mass (kg) */
    int32_t *id;        /* stable particle number */
    uint8_t *kind;      /* enum part_kind */
} part_set;

/* Allocates arrays for `cap` particles (zeroed), n = 0. Returns 0 or -1. */
int part_alloc(part_set *ps, int dim, size_t cap);
/* Grows capacity to at least cap, keeping contents. */
int part_reserve(part_set *ps, size_t cap);
void part_free(part_set *ps);
/* Copies particle `from`'s entries of every array over particle `to`'s (to compact a set in
 * place, keeping the order). */
void part_move(part_set *ps, size_t to, size_t from);

/* Writes /particles into an open writer (any kind), and reads it back from an open file.
 * part_read allocates ps. Errors name file and dataset; a dataset whose length differs from
 * count is an error. */
int part_write_group(hid_t file, const part_set *ps);
int part_read_group(hid_t file, const char *fname, part_set *ps);

/* Refuses a set the solver cannot start from: a position, velocity, density, pressure or mass
 * that is not finite, a density or mass that is not positive, an unknown kind, an id that is
 * negative or repeated. The error names fname, the dataset and the particle's index.
 * 0, or -1 after log_error. */
int part_check(const part_set *ps, const char *fname);

/* Whole-file helpers for kind "particles". */
int part_write_file(const char *path, const part_set *ps, const h5f_meta *meta);
int part_read_file(const char *path, part_set *ps);

#endif
