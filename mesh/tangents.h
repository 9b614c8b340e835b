/* tangents.h - MikkTSpace-compatible per-corner tangents (implemented in tangents.c).
 *
 * Convention (glTF's): tangent = dP/du, bitangent = cross(normal, tangent.xyz) * w points along
 * dP/d(-v), i.e. towards the top of the image (glTF UVs grow downward; normal maps are +Y up),
 * which is what MikkTSpace computes on OpenGL-style flipped UVs, as Blender's glTF exporter does.
 *
 * The algorithm is MikkTSpace's: per triangle the UV-space tangent direction dP/du (sign of
 * the UV area folded in), per corner its Gram-Schmidt projection onto the normal's plane,
 * weighted by the corner angle, summed over every corner with the same position, normal, UV
 * and UV orientation, normalised; w = +1 for orientation-preserving UVs, -1 for mirrored ones.
 * Known limits against the reference implementation: no bit-exact match (double precision
 * here, float there), no quad handling (input is triangles), and degenerate UV triangles
 * take the tangent of a corner sharing their position, normal and UV when one exists, else
 * an arbitrary unit tangent orthogonal to the normal (w = +1) instead of MikkTSpace's
 * neighbour search. Mirrored and unmirrored corners never share a tangent (as in MikkTSpace).
 */
#ifndef MB_MESH_TANGENTS_H
#define MB_MESH_TANGENTS_H

#include "maskbake.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Per-corner tangents: out receives 12 * triangle_count floats (xyz unit, orthogonal to the
 * corner normal, and w = +-1, per corner). corner_normals has 9 * triangle_count floats (unit;
 * a zero normal is replaced by the face normal). mesh must have UVs. Never produces NaN. */
mb_result mb_mesh_corner_tangents(const mb_mesh *mesh, const float *corner_normals, float *out,
                                  mb_error *err);

/* mb_mesh_corner_tangents on the UV set uvs (6 * triangle_count floats, per corner, glTF's v
 * down) instead of mesh->uvs: the frames of a texture's own UV set (a high poly's normal map). */
mb_result mb_mesh_corner_tangents_of(const mb_mesh *mesh, const float *uvs, const float *corner_normals, float *out,
                                     mb_error *err);

/* The tangent frame an engine sees on the exported low poly, per corner: corner_normals
 * (9 * triangle_count floats) are the mesh's own vertex normals, else welded angle-weighted ones
 * (mb_mesh_welded_normals), and corner_tangents (12 * triangle_count) their MikkTSpace-compatible
 * tangents (mb_mesh_corner_tangents). The glTF export writes exactly these; the normal bake
 * encodes in them. mesh must have UVs. */
mb_result mb_mesh_corner_frames(const mb_mesh *mesh, float *corner_normals, float *corner_tangents,
                                mb_error *err);

#ifdef __cplusplus
}
#endif

#endif
