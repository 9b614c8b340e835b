/* mesh_precheck.h - structural checks of PLY, OFF and STL files before OpenMesh reads them
 * (internal to mesh/; implemented in mesh_precheck.c, used by mesh_openmesh.cpp).
 *
 * OpenMesh 9's readers trust every count they read: a corrupt face size makes them push
 * billions of handles, a property line before any element crashes the PLY header parser, a
 * truncated ASCII file silently repeats its last face. So each file is first walked exactly the
 * way OpenMesh will read it, bounded by the file's size, and anything OpenMesh would misread is
 * refused with a one-line reason. What passes is safe to hand to OpenMesh. */
#ifndef MB_MESH_PRECHECK_H
#define MB_MESH_PRECHECK_H

#include "maskbake.h"
#include "mesh/mesh_format.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mb_mesh_file_facts {
    int counts_known;           /* vertices and faces below are exact (PLY, OFF); for OBJ they count
                                   "v" lines and faces of 3+ corners, a hint for reserving memory */
    uint64_t vertices, faces;   /* element counts */
    uint64_t corners;           /* corners of all faces */
    int binary;
    /* Vertex attributes the file may carry; request OpenMesh properties only for these. */
    int may_have_normals, may_have_colors, may_have_uvs;
} mb_mesh_file_facts;

/* Checks an OBJ, PLY, OFF or STL file (other formats: facts with every may_have_* set, MB_OK).
 * MB_ERR_INPUT with "path: reason" for empty, truncated, malformed files, indices out of range
 * and constructs OpenMesh cannot read correctly. Reads the file once (OBJ, PLY, OFF). */
mb_result mb_mesh_file_check(const char *path, mb_mesh_format format, mb_mesh_file_facts *facts, mb_error *err);

#ifdef __cplusplus
}
#endif

#endif
