/* weld.h - vertices that share a position (implemented in analysis.c; internal to the library). */
#ifndef MB_MESH_WELD_H
#define MB_MESH_WELD_H

#include "maskbake.h"

/* canon[v] = the lowest vertex index whose position equals v's (bit-equal, -0 == +0), for every
 * vertex; linear time through a hash table, deterministic. canon has vertex_count entries. */
mb_result mb_mesh_weld_by_position(const mb_mesh *mesh, uint32_t *canon, mb_error *err);

#endif
