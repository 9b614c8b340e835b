/* gltf_write_tinygltf.h - glTF writing through tinygltf (implemented in gltf_write_tinygltf.cpp):
 * the low poly with its baked material, the ORM, normal and mask maps. Plain C; used by
 * pack/gltf_export.c and pack/mesh_save.c. Reading is mesh/'s (mesh/gltf_tinygltf.h). */
#ifndef MB_PACK_GLTF_WRITE_TINYGLTF_H
#define MB_PACK_GLTF_WRITE_TINYGLTF_H

#include "maskbake.h"

#ifdef __cplusplus
extern "C" {
#endif

/* What mb_gltf_write puts in the file besides positions, indices and UVs. Zero = defaults. */
typedef struct mb_gltf_write_options {
    const float *corner_normals;  /* 9 * triangle_count (per corner); NULL: mesh->normals per vertex, if any */
    const float *corner_tangents; /* 12 * triangle_count (xyz, w = +-1) or NULL; needs normals */
    int write_colors;             /* nonzero: COLOR_0 from mesh->colors (clamped to [0, 1]) */
    const char *orm_uri;          /* non-NULL: one material whose occlusion and metallicRoughness
                                     textures are this image (relative URI); mesh materials ignored */
    const char *mask_uri;         /* named in the baked material's extras as hdrp_mask_map (with
                                     orm_uri and no mask_uri: "mask.png") */
    const char *normal_uri;       /* non-NULL: the baked material's normalTexture (relative URI) */
    int has_factors;              /* nonzero without orm_uri: the baked material's metallic and
                                     roughness factors are these (with orm_uri they are 1) */
    float metallic_factor, roughness_factor;
    const char *material_name;    /* the baked material's name, default "maskbake". The baked
                                     material (replacing the mesh's) exists when orm_uri,
                                     normal_uri or has_factors is set */
    int binary;                   /* nonzero: GLB; also chosen by a ".glb" path */
    int texcoord;                 /* > 0 with lower_uvs: mesh->uvs is TEXCOORD_<texcoord>, the set
                                     the baked textures sample (their texCoord) */
    const float *const *lower_uvs; /* texcoord arrays of 6 * triangle_count per-corner UVs,
                                      written as TEXCOORD_0 .. TEXCOORD_<texcoord - 1> */
    const mb_gltf_material_maps *material_maps; /* non-NULL: mesh->material_count entries; the
                                      mesh's materials are kept (name, base colour), one primitive
                                      each, and material m's textures are material_maps[m]'s
                                      (orm_uri, mask_uri, normal_uri and material_name unused;
                                      has_factors applies to a material without an ORM map) */
} mb_gltf_write_options;

/* Writes mesh as glTF 2.0: one node, one mesh, one primitive per used material (or one). glTF
 * vertices are the distinct (vertex, normal, UV, tangent) corners, so seams split vertices.
 * Floats, POSITION min/max, targets, 4-byte alignment; asset.generator "maskbake <version>".
 * .gltf + .bin (named after the .gltf, URI relative) or .glb. Both files are written under
 * temporary names and renamed, .bin first. A ".gltf" path with binary set is MB_ERR_USAGE. */
mb_result mb_gltf_write(const char *path, const mb_mesh *mesh, const mb_gltf_write_options *opts,
                        mb_error *err);

/* Writes mesh as a minimal glTF/GLB (positions, normals, UV0, colours, material factors), chosen
 * by extension, for fixtures and round trips: mb_gltf_write with the mesh's own attributes. */
mb_result mb_gltf_save_mesh(const char *path, const mb_mesh *mesh, mb_error *err);

#ifdef __cplusplus
}
#endif

#endif
