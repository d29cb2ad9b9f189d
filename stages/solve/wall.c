/* The boundary methods' table (wall.h): one row per method, in enum sol_wall_kind's order. */
#include <string.h>

#include "wall.h"

const wall_method *const wall_methods[SOL_WALL_N] = {
    [SOL_WALL_SA] = &wall_sa_method,
};

int wall_find(const char *name) {
    for (int k = 0; k < SOL_WALL_N; k++)
        if (strcmp(wall_methods[k]->name, name) == 0) return k;
    return -1;
}
