/* quads.h - the high poly's triangles paired into Embree quads (internal to bake/).
 *
 * Sculpts are quad meshes that exporters triangulate, so most triangles share an edge with the
 * other half of their quad. Embree traces a quad (v0, v1, v2, v3) as the two triangles
 * (v0, v1, v3) and (v2, v3, v1); a pair of triangles (a, b, c) and (c, b, d) sharing the edge
 * b -> c becomes the quad (a, b, d, c), whose two triangles are exactly the input ones. Half as
 * many primitives halve the BVH build (4M-triangle Suzanne: 1.02 s -> 0.51 s on 2 cores) and
 * the traversal gets a few percent faster; the triangles, and so every hit, stay the same
 * surfaces.
 */
#ifndef MB_BAKE_QUADS_H
#define MB_BAKE_QUADS_H

#include "maskbake.h"

#include <stddef.h>
#include <stdint.h>

#define MB_QUAD_NO_TRIANGLE UINT32_MAX

/* The quads of a triangle mesh; the caller frees both arrays with free(). */
typedef struct mb_quads {
    uint32_t *indices;   /* 4 per quad: (a, b, d, c) for a pair, (a, b, c, c) for a lone triangle */
    uint32_t *triangles; /* 2 per quad: the triangle of (v0, v1, v3), then of (v2, v3, v1) or
                            MB_QUAD_NO_TRIANGLE for a lone triangle */
    size_t count;        /* quads */
    size_t pairs;        /* quads that hold two triangles */
} mb_quads;

/* Pairs the triangles indices[0 .. 3 * triangle_count) (vertices < vertex_count) greedily in
 * triangle order: each unpaired triangle takes the first unpaired neighbour, across its edges
 * longest first (positions: 3 floats a vertex; NULL = edge order) and in the order of the
 * triangles around the edge's far vertex, that has the shared edge reversed (the same winding)
 * and three distinct vertices as it has. Every triangle lands in exactly one quad.
 * Deterministic; MB_ERR_NOMEM when the temporary vertex-to-triangle lists (12 bytes a
 * triangle) or the output do not fit. */
mb_result mb_quads_pair(const uint32_t *indices, size_t triangle_count, size_t vertex_count, const float *positions,
                        mb_quads *out, mb_error *err);

/* Embree's hit (u, v) on quad q (its parametrization: (0,0) at v0, (1,0) at v1, (0,1) at v3,
 * (1,1) at v2) as the triangle it lies on and that triangle's own barycentrics (u, v) in the
 * order of tri_indices, the mesh's. A hit on the shared diagonal goes to the first triangle. */
void mb_quads_hit_triangle(const mb_quads *quads, const uint32_t *tri_indices, uint32_t q, float u, float v,
                           uint32_t *triangle, float *tu, float *tv);

void mb_quads_free(mb_quads *quads);

#endif
