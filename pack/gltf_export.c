/* gltf_export.c - the low poly as a glTF ready for an engine: normals (the mesh's own, else
 * welded averaged ones, the same the bake projected along), MikkTSpace-compatible tangents,
 * UV set 0, and one material whose occlusion and metallicRoughness textures are the ORM image
 * and whose normalTexture is the baked normal map, with the HDRP mask map named in its extras.
 * The file itself is written by the tinygltf shim (vertex splitting at seams, buffers, atomic
 * rename); images are written by the caller (OIIO). */
#include "maskbake.h"
#include "mesh/gltf_tinygltf.h"
#include "mesh/tangents.h"

#include <stdlib.h>
#include <string.h>

mb_result mb_gltf_export(const char *path, const mb_mesh *low, const mb_gltf_export_options *opts,
                         mb_error *err)
{
    static const mb_gltf_export_options defaults;
    if (!opts)
        opts = &defaults;
    if (!path || !low)
        return mb_error_set(err, MB_ERR_USAGE, "mb_gltf_export: path and mesh are required");
    if (!low->uvs || low->triangle_count == 0)
        return mb_error_set(err, MB_ERR_INPUT, "%s: the low poly has %s", path,
                            low->triangle_count ? "no UVs (the textures need UV set 0)" : "no triangles");
    const size_t nt = low->triangle_count, nv = low->vertex_count;
    for (size_t i = 0; i < 3 * nt; ++i)
        if (low->indices[i] >= nv)
            return mb_error_set(err, MB_ERR_INPUT, "%s: triangle %zu uses vertex %u of %zu", path, i / 3,
                                (unsigned)low->indices[i], nv);

    float *corner_normals = malloc(9 * nt * sizeof *corner_normals);
    float *corner_tangents = malloc(12 * nt * sizeof *corner_tangents);
    mb_result r = corner_normals && corner_tangents ? MB_OK
                  : mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for %zu triangles", path, nt);
    if (r == MB_OK)
        r = mb_mesh_corner_frames(low, corner_normals, corner_tangents, err);
    if (r == MB_OK) {
        /* The exported model carries only what the baked textures assume: vertex colours
         * would tint the base colour and the source materials are replaced by the ORM one. */
        mb_mesh view = *low;
        view.normals = NULL;
        view.colors = NULL;
        view.triangle_materials = NULL;
        view.materials = NULL;
        view.material_count = 0;
        mb_gltf_write_options w;
        memset(&w, 0, sizeof w);
        w.corner_normals = corner_normals;
        w.corner_tangents = corner_tangents;
        w.orm_uri = opts->orm_uri || opts->exact_uris ? opts->orm_uri : "orm.png";
        w.mask_uri = opts->mask_uri || opts->exact_uris ? opts->mask_uri : "mask.png";
        w.normal_uri = opts->normal_uri;
        w.has_factors = opts->has_factors;
        w.metallic_factor = opts->metallic_factor;
        w.roughness_factor = opts->roughness_factor;
        w.material_name = opts->material_name ? opts->material_name : "maskbake";
        w.binary = opts->binary;
        r = mb_gltf_write(path, &view, &w, err);
    }
    free(corner_normals);
    free(corner_tangents);
    return r;
}
