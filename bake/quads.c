/* quads.c - greedy pairing of triangles into quads, and quad hits back to triangles. */
#include "bake/quads.h"

#include <stdlib.h>
#include <string.h>

static int distinct3(const uint32_t *t) { return t[0] != t[1] && t[1] != t[2] && t[2] != t[0]; }

/* The vertex d of o = (.., c, b, d ..) when o holds the edge c -> b and three distinct vertices,
 * none of them a; else MB_QUAD_NO_TRIANGLE. */
static uint32_t partner_apex(const uint32_t *to, uint32_t a, uint32_t b, uint32_t c)
{
    if (!distinct3(to))
        return MB_QUAD_NO_TRIANGLE;
    const int m = to[0] == c ? 0 : to[1] == c ? 1 : to[2] == c ? 2 : -1;
    if (m < 0 || to[(m + 1) % 3] != b || to[(m + 2) % 3] == a) /* d == a: t turned over */
        return MB_QUAD_NO_TRIANGLE;
    return to[(m + 2) % 3];
}

/* t's edges (k: tt[k] -> tt[k + 1]) longest first, ties in edge order. */
static void edges_longest_first(const uint32_t *tt, const float *positions, int order[3])
{
    order[0] = 0, order[1] = 1, order[2] = 2;
    if (!positions)
        return;
    float len[3];
    for (int k = 0; k < 3; ++k) {
        const float *p = positions + 3 * (size_t)tt[k], *q = positions + 3 * (size_t)tt[(k + 1) % 3];
        const float d[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
        len[k] = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    }
    for (int i = 1; i < 3; ++i) /* insertion sort of three, stable */
        for (int j = i; j > 0 && len[order[j]] > len[order[j - 1]]; --j) {
            int x = order[j];
            order[j] = order[j - 1], order[j - 1] = x;
        }
}

mb_result mb_quads_pair(const uint32_t *indices, size_t triangle_count, size_t vertex_count, const float *positions,
                        mb_quads *out, mb_error *err)
{
    memset(out, 0, sizeof *out);
    const size_t corners = 3 * triangle_count;
    /* The triangles around each vertex, in triangle order (a counting sort by vertex). */
    uint32_t *start = calloc(vertex_count + 1, sizeof *start);
    uint32_t *around = malloc((corners ? corners : 1) * sizeof *around);
    uint8_t *taken = calloc(triangle_count ? triangle_count : 1, 1);
    out->indices = malloc((triangle_count ? triangle_count : 1) * 4 * sizeof *out->indices);
    out->triangles = malloc((triangle_count ? triangle_count : 1) * 2 * sizeof *out->triangles);
    if (!start || !around || !taken || !out->indices || !out->triangles) {
        free(start), free(around), free(taken);
        mb_quads_free(out);
        return mb_error_set(err, MB_ERR_NOMEM, "high poly: out of memory pairing %zu triangles into quads",
                            triangle_count);
    }
    for (size_t i = 0; i < corners; ++i)
        start[indices[i] + 1]++;
    for (size_t v = 0; v < vertex_count; ++v)
        start[v + 1] += start[v];
    for (size_t t = 0; t < triangle_count; ++t)
        for (int k = 0; k < 3; ++k)
            around[start[indices[3 * t + k]]++] = (uint32_t)t;
    /* start[v] now ends v's list: shift back so it starts it again. */
    for (size_t v = vertex_count; v > 0; --v)
        start[v] = start[v - 1];
    start[0] = 0;

    /* Each triangle takes the first free partner across its longest edge, then the next: a
     * triangulated quad's diagonal is its triangles' longest edge, so the quad comes back whole
     * instead of as two triangles of neighbouring quads, whose box is twice as large. On the
     * 2.1M-triangle sculpt fixture (bench_bvh, 2048², 64 samples) the first free partner in edge
     * order traced the AO rays 8% slower than the triangles did. On Blender's 4M-triangle
     * Suzanne every triangle pairs, in 0.1 s (one thread). */
    size_t q = 0;
    for (size_t t = 0; t < triangle_count; ++t) {
        if (taken[t])
            continue;
        taken[t] = 1;
        const uint32_t *tt = indices + 3 * t;
        uint32_t *quad = out->indices + 4 * q, *tris = out->triangles + 2 * q;
        int paired = 0;
        int order[3];
        edges_longest_first(tt, positions, order);
        for (int e = 0; e < 3 && !paired && distinct3(tt); ++e) {
            /* The edge b -> c of t = (.., b, c, a ..); the partner holds c -> b. */
            const int k = order[e];
            const uint32_t b = tt[k], c = tt[(k + 1) % 3], a = tt[(k + 2) % 3];
            for (uint32_t j = start[c]; j < start[c + 1] && !paired; ++j) {
                const uint32_t o = around[j];
                const uint32_t d = taken[o] ? MB_QUAD_NO_TRIANGLE : partner_apex(indices + 3 * (size_t)o, a, b, c);
                if (d == MB_QUAD_NO_TRIANGLE)
                    continue;
                quad[0] = a, quad[1] = b, quad[2] = d, quad[3] = c;
                tris[0] = (uint32_t)t, tris[1] = o;
                taken[o] = 1;
                paired = 1;
            }
        }
        if (!paired) {
            quad[0] = tt[0], quad[1] = tt[1], quad[2] = tt[2], quad[3] = tt[2];
            tris[0] = (uint32_t)t, tris[1] = MB_QUAD_NO_TRIANGLE;
        }
        out->pairs += (size_t)paired;
        ++q;
    }
    out->count = q;
    free(start), free(around), free(taken);
    return MB_OK;
}

void mb_quads_hit_triangle(const mb_quads *quads, const uint32_t *tri_indices, uint32_t q, float u, float v,
                           uint32_t *triangle, float *tu, float *tv)
{
    const uint32_t *qi = quads->indices + 4 * (size_t)q, *tris = quads->triangles + 2 * (size_t)q;
    if (tris[1] == MB_QUAD_NO_TRIANGLE) { /* (a, b, c, c): the first triangle is the triangle */
        *triangle = tris[0], *tu = u, *tv = v;
        return;
    }
    /* The hit triangle's corners in the quad and their weights (Embree's convention). */
    uint32_t corner[3];
    float weight[3];
    if (u + v <= 1.0f) {
        *triangle = tris[0];
        corner[0] = qi[0], corner[1] = qi[1], corner[2] = qi[3];
        weight[0] = 1.0f - u - v, weight[1] = u, weight[2] = v;
    } else {
        *triangle = tris[1];
        corner[0] = qi[2], corner[1] = qi[3], corner[2] = qi[1];
        weight[0] = u + v - 1.0f, weight[1] = 1.0f - u, weight[2] = 1.0f - v;
    }
    const uint32_t *t = tri_indices + 3 * (size_t)*triangle;
    float w[3] = {0, 0, 0};
    for (int k = 1; k < 3; ++k)
        for (int j = 0; j < 3; ++j)
            if (corner[j] == t[k])
                w[k] = weight[j];
    *tu = w[1], *tv = w[2];
}

void mb_quads_free(mb_quads *quads)
{
    free(quads->indices);
    free(quads->triangles);
    memset(quads, 0, sizeof *quads);
}
