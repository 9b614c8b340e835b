/* mesh_save.c - mb_mesh_save: a mesh to a file by extension, OBJ, PLY, OFF and STL through the
 * OpenMesh shim (mesh/), glTF and GLB through pack/'s glTF writer, which is the one that knows
 * materials and their maps (mesh/ only reads glTF). */
#include "maskbake.h"
#include "mesh/mesh_format.h"
#include "mesh/mesh_openmesh.h"
#include "pack/gltf_write_tinygltf.h"

mb_result mb_mesh_save(const char *path, const mb_mesh *mesh, mb_error *err)
{
    /* Refuse to write what mb_mesh_load would reject: a file we cannot read back is no output. */
    mb_result r = mb_mesh_validate(mesh, path, 0, err);
    if (r != MB_OK)
        return r;
    switch (mb_mesh_format_from_path(path)) {
    case MB_MESH_FORMAT_OBJ:
    case MB_MESH_FORMAT_PLY:
    case MB_MESH_FORMAT_OFF:
    case MB_MESH_FORMAT_STL:
        return mb_openmesh_save(path, mesh, err);
    case MB_MESH_FORMAT_GLTF:
    case MB_MESH_FORMAT_GLB:
        return mb_gltf_save_mesh(path, mesh, err);
    default:
        return mb_error_set(err, MB_ERR_USAGE,
                            "%s: unknown mesh format (expected .obj, .ply, .off, .stl, .gltf or .glb)", path);
    }
}
