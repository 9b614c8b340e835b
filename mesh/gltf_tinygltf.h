/* gltf_tinygltf.h - glTF reading through tinygltf (implemented in gltf_tinygltf.cpp). Plain C;
 * used by mesh/load.c. Writing, which knows the baked material and its maps, is pack/'s
 * (pack/gltf_write_tinygltf.h).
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
 * - Parts (bake groups): each drawn node's name, else its mesh's name, names the triangles of
 *   that instance; one part per distinct name in order of first use. A file where no drawn node
 *   or its mesh has a name has no parts.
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

#ifdef __cplusplus
}
#endif

#endif
