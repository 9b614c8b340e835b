/* mesh_openmesh.h - the only door to OpenMesh (implemented in mesh_openmesh.cpp). Plain C. */
#ifndef MB_MESH_OPENMESH_H
#define MB_MESH_OPENMESH_H

#include "maskbake.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Counts the triangles that a manifold halfedge mesh built from mesh in triangle order cannot
 * take: OpenMesh's add_face refuses them (complex vertex, complex edge, no gap to re-link a
 * patch). Corners are the welded vertices canon[index] (identity when canon is NULL); triangles
 * degenerate after welding are not offered. Prints nothing. */
mb_result mb_openmesh_count_nonmanifold_faces(const mb_mesh *mesh, const uint32_t *canon, size_t *count,
                                              mb_error *err);

/* Writes OBJ (per-corner vt, no colours), PLY (binary, vertex u/v), OFF (vertex st) or STL (binary) by
 * extension, UVs flipped back to bottom-left origin. For PLY and OFF, vertices whose corners
 * carry different UVs are split so seams survive. Temporary name, renamed when complete. */
mb_result mb_openmesh_save(const char *path, const mb_mesh *mesh, mb_error *err);

#ifdef __cplusplus
}
#endif

#endif
