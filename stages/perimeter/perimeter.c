/* spate-perimeter: the whole boundary of a study, its file and its report (perimeter.h). */
#include "perimeter.h"

#include <string.h>

#include "../../common/log.h"

int perimeter_build(const case_t *c, const ter_grid *t, const char *src, const double *level,
                    boundary_set *b, perim_report *rep) {
    memset(rep, 0, sizeof *rep);
    boundary_init(b, 3);
    if (c->dim != 3) {
        log_error("%s: [domain] dim = %d: spate-perimeter builds 3D boundaries (dim = 3)",
                  c->path, c->dim);
        return -1;
    }
    const case_perimeter *p = &c->perimeter;
    double wh = p->wall_height > 0 ? p->wall_height : 10.0 * c->dx;
    if (p->nodata_walls && !(wh > 0)) {
        log_error("%s: [perimeter] wall_height: must be > 0 (default 10 dx needs [domain] dx)",
                  c->path);
        return -1;
    }
    if (perim_terrain(t, src, level, p->simplify, p->slip, p->nodata_walls, wh, b, rep) < 0)
        goto fail;
    for (int i = 0; i < c->nstructures; i++) {
        rep->nmesh = i + 1;
        if (perim_structure(c, i, t, b, &rep->mesh[i]) < 0) goto fail;
    }
    return 0;
fail:
    boundary_free(b);
    return -1;
}

int perimeter_write(const char *path, const case_t *c, const ter_grid *t, const char *input_name,
                    const char *input_path, const boundary_set *b) {
    char inputs[8192] = "";
    if (h5f_input_line(inputs, sizeof inputs, input_name, input_path) < 0 ||
        h5f_input_line(inputs, sizeof inputs, "case", c->path) < 0)
        return -1;
    for (int i = 0; i < c->nstructures; i++) {
        char name[CASE_NAME_MAX + 16];
        snprintf(name, sizeof name, "structure:%s", c->structures[i].name);
        if (h5f_input_line(inputs, sizeof inputs, name, c->structures[i].mesh) < 0) return -1;
    }
    h5f_meta meta = {t->crs_wkt, {t->origin[0], t->origin[1], t->origin[2]}, inputs};
    return boundary_write_file(path, b, &meta);
}

void perimeter_report_print(FILE *f, const perim_report *rep) {
    fprintf(f, "terrain: %zu valid cells, %zu faces (%zu before simplification)\n",
            rep->cells_valid, rep->terrain_faces, rep->terrain_faces_full);
    if (rep->wall_faces)
        fprintf(f, "walls: %zu NODATA wall faces up to local z %.3f m\n", rep->wall_faces,
                rep->wall_top);
    else
        fprintf(f, "walls: none\n");
    for (int i = 0; i < rep->nmesh; i++) {
        const perim_mesh_report *m = &rep->mesh[i];
        fprintf(f,
                "structure %s (%s): %zu faces read, %zu degenerate removed, %zu duplicates "
                "removed, %zu flipped, %zu open edges, %zu non-manifold edges, %zu shells, "
                "volume %.6g m3, %zu faces stored",
                m->name, m->mesh, m->faces_read, m->degenerate, m->duplicates, m->flipped,
                m->open_edges, m->nonmanifold_edges, m->shells, m->volume, m->faces);
        if (m->ignored) fprintf(f, ", %zu points/lines ignored", m->ignored);
        if (m->conflicts) fprintf(f, ", %zu non-orientable edges", m->conflicts);
        fputc('\n', f);
    }
}
