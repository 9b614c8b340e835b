/* gltf_tinygltf.h - the only door to tinygltf (implemented in gltf_tinygltf.cpp, the one C++
 * file that includes tiny_gltf.h). Plain C; used by mesh/load.c and pack/gltf_export.c.
 *
 * Loading rules (mb_gltf_load_mesh):
 * - Files: the .gltf/.glb (chosen by content) and every buffer file must be regular files; they
 *   are opened with O_NONBLOCK and checked with fstat, so a FIFO fails at once. This file reads
 *   them itself (the GLB BIN chunk straight into buffer 0, data URIs decoded, .bin files read
 *   for exactly byteLength bytes, which may be fewer than the file holds) and hands tinygltf
 *   only the JSON; images are never opened or decoded.
 * - extensionsRequired is checked before any buffer is read: KHR_draco_mesh_compression and
 *   every extension not listed here are MB_ERR_INPUT naming the extension. Supported:
 *   EXT_meshopt_compression (decoded with meshoptimizer; fallback buffers are never read),
 *   KHR_mesh_quantization, KHR_texture_transform, and those that only add shading, lights,
 *   texture formats or metadata (KHR_materials_*, KHR_texture_*, EXT_texture_*,
 *   KHR_lights_punctual, KHR_xmp*, KHR_animation_pointer, EXT_lights_image_based).
 * - Scene: the default scene (scene 0 when unset); with no scenes, every root node.
 * - Every mesh under those nodes, once per node that references it, with the node's world
 *   transform (matrix or TRS, composed down the hierarchy). Normals use the inverse-transpose;
 *   a negative determinant (mirror) reverses the winding so front faces stay front faces.
 * - Modes TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN (strip/fan triangles with a repeated index
 *   are stitching, dropped); POINTS and LINES* primitives are skipped and counted.
 * - Attributes POSITION, NORMAL, TEXCOORD_<uv_set>, COLOR_0 (vec3 -> alpha 1): any component
 *   type, `normalized` honoured, byteStride, sparse accessors applied. Indices u8/u16/u32.
 *   A NaN or Inf in any of them is MB_ERR_INPUT naming the attribute and element.
 * - Optional attributes across primitives: normals are kept only when every primitive has
 *   them; UVs when any has them (primitives without get (0,0): zero UV area, so nothing of
 *   theirs is baked); colours when any has them (the others get glTF's default white). A
 *   uv_set > 0 that no primitive has is MB_ERR_INPUT.
 * - Materials: name, baseColorFactor, metallicFactor, roughnessFactor, one entry per file
 *   material in file order (plus "default" for primitives without one), and every triangle's
 *   material. UVs follow the material's base-colour texture, else its first texture among
 *   metallicRoughness, normal, occlusion, emissive: that texture's KHR_texture_transform
 *   (T * R * S) is applied to the material's corners when its texCoord is the loaded set, and
 *   recorded in mb_material (uv_texture, uv_texture_set, uv_transform_applied, uv_transform).
 * - Skins, morph targets and EXT_mesh_gpu_instancing (unless required) are ignored: the bind
 *   pose is loaded.
 * - Buffers are little-endian, as the specification says.
 */
#ifndef MB_MESH_GLTF_TINYGLTF_H
#define MB_MESH_GLTF_TINYGLTF_H

#include "maskbake.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Facts a glTF load learned, beyond what mb_mesh holds. */
typedef struct mb_gltf_load_info {
    size_t primitives_loaded;   /* triangle primitives appended (counted once per node instance) */
    size_t primitives_skipped;  /* points / lines primitives (no triangles to bake) */
    size_t mesh_instances;      /* nodes with a mesh in the loaded scene */
} mb_gltf_load_info;

/* Loads every triangle primitive of the default scene (node transforms applied) of a .gltf or
 * .glb into *out. UVs stay in glTF's convention. Does not run mb_mesh_validate, but every
 * accessor range and index is checked: MB_ERR_INPUT naming path on any violation, *out zeroed. */
mb_result mb_gltf_load_mesh(const char *path, mb_mesh *out, mb_error *err);

/* mb_gltf_load_mesh with options (NULL: defaults; uv_set picks TEXCOORD_<n>, require_uvs is
 * mb_mesh_validate's business) that also fills *info (may be NULL). */
mb_result mb_gltf_load_mesh_info(const char *path, const mb_load_options *opts, mb_mesh *out,
                                 mb_gltf_load_info *info, mb_error *err);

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
