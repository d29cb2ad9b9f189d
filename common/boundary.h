/* boundary: fixed frontiers as faces, and their HDF5 file (kind "boundary").
 *
 * 2D: a face is a side (segment) of 2 vertices; 3D: a planar convex polygon of 3 or 4 vertices
 * (triangle: 4th index -1). Normals are not stored: the solver orients each face towards the
 * particle that sees it, so input orientation does not matter for lab walls.
 * Layout (schema_version 1): /boundary/vertices (double, nv x 3), /boundary/faces (int32, nf x 4,
 * unused slots -1), /boundary/slip (uint8, nf: 0 free slip, 1 no slip), /boundary/velocity
 * (double, nf x 3, wall velocity m/s), /boundary/group (int32, nf: index of the case wall), and
 * attribute dim (int64) on /boundary; for viewers, /boundary/xdmf_topology (int32) holds the faces
 * as an XDMF Mixed topology (per face its cell type 4 triangle or 5 quadrilateral, in 2D 2 polyline
 * followed by the node count 2, then the vertex indices), which boundary_write_xdmf's index names.
 * The solver does not read it. */
#ifndef SPATE_BOUNDARY_H
#define SPATE_BOUNDARY_H

#include <stddef.h>
#include <stdint.h>

#include "h5f.h"

#define BOUNDARY_SCHEMA_VERSION 1

typedef struct {
    int dim;
    size_t nv, nf, vcap, fcap;
    double *vert;       /* nv x 3 (z = 0 in 2D) */
    int32_t *face;      /* nf x 4, unused -1 */
    uint8_t *slip;      /* nf */
    double *vel;        /* nf x 3 */
    int32_t *group;     /* nf */
    int has_xdmf_topology; /* boundary_read_file: the file has /boundary/xdmf_topology */
} boundary_set;

void boundary_init(boundary_set *b, int dim);
void boundary_free(boundary_set *b);
/* Adds a vertex; returns its index or -1 on allocation failure. */
int boundary_add_vertex(boundary_set *b, double x, double y, double z);
/* Adds a face of nvf (2..4) vertex indices; returns its index or -1. */
int boundary_add_face(boundary_set *b, const int32_t *idx, int nvf, int slip, const double vel[3], int group);

int boundary_write_file(const char *path, const boundary_set *b, const h5f_meta *meta);
int boundary_read_file(const char *path, boundary_set *b);

/* Length of the faces' XDMF Mixed topology array (the dataset /boundary/xdmf_topology). */
size_t boundary_xdmf_topology_len(const boundary_set *b);

/* Writes the ParaView index PATH of the boundary b as stored in the HDF5 file h5 (the name the
 * index uses, relative to PATH's folder): one Mixed grid of the faces with the cell attributes
 * group, slip and velocity, in the file's local coordinates, and the study's map origin as an
 * Information element. Atomic (common/textfile.h): 0, or -1 after log_error. */
int boundary_write_xdmf(const char *path, const char *h5, const boundary_set *b,
                        const double origin[3]);

#endif
