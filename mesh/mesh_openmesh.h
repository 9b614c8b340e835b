/* mesh_openmesh.h - the only door to OpenMesh (implemented in mesh_openmesh.cpp). Plain C. */
#ifndef MB_MESH_OPENMESH_H
#define MB_MESH_OPENMESH_H

#include "maskbake.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Loads OBJ, PLY, OFF or STL into *out: polygons fan-triangulated (counted in polygons_split),
 * per-corner UVs as the file gives them per face corner, else from vertex UVs (PLY u/v, OFF st),
 * flipped to glTF's v-down convention (v' = 1 - v); vertex colours (RGBA in [0, 1]) and normals
 * where present; non-manifold faces kept with duplicated vertices and counted. Truncated or
 * malformed files are MB_ERR_INPUT naming the file. OpenMesh's log output is silenced.
 * Does not run mb_mesh_validate. On failure *out is zeroed. */
mb_result mb_openmesh_load(const char *path, mb_mesh *out, mb_error *err);

/* Writes OBJ (per-corner vt, no colours), PLY (binary, vertex u/v), OFF (vertex st) or STL (binary) by
 * extension, UVs flipped back to bottom-left origin. For PLY and OFF, vertices whose corners
 * carry different UVs are split so seams survive. Temporary name, renamed when complete. */
mb_result mb_openmesh_save(const char *path, const mb_mesh *mesh, mb_error *err);

#ifdef __cplusplus
}
#endif

#endif
