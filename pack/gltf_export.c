/* gltf_export.c - the low poly as a glTF ready for an engine: normals (the mesh's own, else
 * welded averaged ones, the same the bake projected along), MikkTSpace-compatible tangents,
 * UV set 0, and one material whose occlusion and metallicRoughness textures are the ORM image
 * and whose normalTexture is the baked normal map, with the HDRP mask map named in its extras
 * (or, per material, the low poly's materials each with its own maps).
 * The file itself is written by the tinygltf shim (vertex splitting at seams, buffers, atomic
 * rename); images are written by the caller (OIIO). */
#include "maskbake.h"
#include "pack/gltf_write_tinygltf.h"
#include "mesh/tangents.h"

#include <stdlib.h>
#include <string.h>

/* The frames of each material's triangles computed on those triangles alone (the sub-mesh a
 * bake of that material alone sees, mb_mesh_select_triangles), scattered back in low's triangle
 * order: where materials share vertices, each side keeps the frame its own normal map encodes. */
static mb_result material_corner_frames(const char *path, const mb_mesh *low, float *normals, float *tangents,
                                        mb_error *err)
{
    const size_t nt = low->triangle_count;
    if (!low->triangle_materials || !low->material_count)
        return mb_error_set(err, MB_ERR_USAGE, "%s: per-material maps need a mesh with materials", path);
    unsigned char *keep = malloc(nt);
    float *sub_n = malloc(9 * nt * sizeof *sub_n), *sub_t = malloc(12 * nt * sizeof *sub_t);
    mb_result r = keep && sub_n && sub_t ? MB_OK : mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory", path);
    for (size_t m = 0; r == MB_OK && m < low->material_count; ++m) {
        size_t kept = 0;
        for (size_t t = 0; t < nt; ++t)
            kept += (keep[t] = low->triangle_materials[t] == (uint32_t)m);
        if (!kept)
            continue;
        mb_mesh sub;
        if ((r = mb_mesh_select_triangles(low, keep, &sub, err)) != MB_OK)
            break;
        r = mb_mesh_corner_frames(&sub, sub_n, sub_t, err);
        mb_mesh_free(&sub);
        for (size_t t = 0, k = 0; r == MB_OK && t < nt; ++t)
            if (keep[t]) {
                memcpy(normals + 9 * t, sub_n + 9 * k, 9 * sizeof *sub_n);
                memcpy(tangents + 12 * t, sub_t + 12 * k, 12 * sizeof *sub_t);
                ++k;
            }
    }
    free(keep);
    free(sub_n);
    free(sub_t);
    return r;
}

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
    if (r == MB_OK && opts->material_maps)
        r = material_corner_frames(path, low, corner_normals, corner_tangents, err);
    else if (r == MB_OK)
        r = mb_mesh_corner_frames(low, corner_normals, corner_tangents, err);
    if (r == MB_OK) {
        /* The exported model carries only what the baked textures assume: vertex colours
         * would tint the base colour, and the source materials are replaced by the ORM one
         * unless each material has maps of its own. */
        mb_mesh view = *low;
        view.normals = NULL;
        view.colors = NULL;
        if (!opts->material_maps) {
            view.triangle_materials = NULL;
            view.materials = NULL;
            view.material_count = 0;
        }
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
        w.texcoord = opts->uv_set;
        w.lower_uvs = opts->lower_uvs;
        w.material_maps = opts->material_maps;
        r = mb_gltf_write(path, &view, &w, err);
    }
    free(corner_normals);
    free(corner_tangents);
    return r;
}
