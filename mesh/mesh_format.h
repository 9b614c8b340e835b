/* mesh_format.h - which file format a mesh path names (internal to mesh/). One place decides,
 * so the loader's dispatch and the OpenMesh shim's format-specific checks always agree. */
#ifndef MB_MESH_FORMAT_H
#define MB_MESH_FORMAT_H

#ifdef __cplusplus
extern "C" {
#endif

typedef enum mb_mesh_format {
    MB_MESH_FORMAT_UNKNOWN = 0,
    MB_MESH_FORMAT_OBJ,
    MB_MESH_FORMAT_PLY,
    MB_MESH_FORMAT_OFF,
    MB_MESH_FORMAT_STL,
    MB_MESH_FORMAT_GLTF,
    MB_MESH_FORMAT_GLB
} mb_mesh_format;

/* Format from the path's extension, compared case-insensitively ("MESH.OBJ" is OBJ). */
mb_mesh_format mb_mesh_format_from_path(const char *path);

#ifdef __cplusplus
}
#endif

#endif
