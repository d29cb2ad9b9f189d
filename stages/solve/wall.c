/* The boundary methods' table (wall.h): one row per method, in enum sol_wall_kind's order. */
#include "wall.h"

const wall_method *const wall_methods[SOL_WALL_N] = {
    [SOL_WALL_SA] = &wall_sa_method,
};
