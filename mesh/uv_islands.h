/* uv_islands.h - the UV islands of a mesh: triangles joined wherever they share a UV edge
 * (internal to the library; the denoiser never mixes texels of different islands). */
#ifndef MB_MESH_UV_ISLANDS_H
#define MB_MESH_UV_ISLANDS_H

#include "maskbake.h"

/* island[t] = the island of triangle t, numbered 0, 1, ... in order of each island's lowest
 * triangle; *count (may be NULL) gets the number of islands. Two triangles are in one island
 * when a chain of triangles links them, each sharing an edge with the next whose two corner UVs
 * are equal bit for bit (-0 folded into +0) in both: a UV seam splits islands even where the 3D
 * edge is shared. island has mesh->triangle_count entries; the mesh must have UVs. */
mb_result mb_mesh_uv_islands(const mb_mesh *mesh, uint32_t *island, uint32_t *count, mb_error *err);

#endif
