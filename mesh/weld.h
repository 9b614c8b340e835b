/* weld.h - welding vertices by exact position (internal to the library; implemented in analysis.c,
 * which welds for edge counts and normals, and used by the STL reader, whose format has no
 * shared vertices). */
#ifndef MB_MESH_WELD_H
#define MB_MESH_WELD_H

#include "maskbake.h"

/* canon[v] = the lowest index whose position (3 doubles at positions + 3 v) equals v's, bit for
 * bit after folding -0 into +0. Linear time, deterministic. count must be below 2^32 - 1. */
mb_result mb_weld_positions(const double *positions, size_t count, uint32_t *canon, mb_error *err);

#endif
