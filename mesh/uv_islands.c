/* uv_islands.c - UV islands by union-find over triangles that share a UV edge (uv_islands.h).
 * An edge is keyed by its two corner UVs alone, sorted, so the key does not depend on vertex
 * numbering (a loader that split vertices at hard normals keeps one island across them). */
#include "mesh/uv_islands.h"

#include <stdlib.h>
#include <string.h>

typedef struct uv_edge {
    uint32_t key[4]; /* the two corners' (u, v) bits, the lower corner first */
    uint32_t triangle;
} uv_edge;

static uint32_t uv_bits(float f)
{
    uint32_t b;
    if (f == 0.0f)
        f = 0.0f; /* -0 and +0 are one place */
    memcpy(&b, &f, sizeof b);
    return b;
}

static int edge_compare(const void *pa, const void *pb)
{
    const uv_edge *a = pa, *b = pb;
    for (int i = 0; i < 4; ++i)
        if (a->key[i] != b->key[i])
            return a->key[i] < b->key[i] ? -1 : 1;
    return a->triangle < b->triangle ? -1 : a->triangle > b->triangle;
}

static uint32_t find_root(uint32_t *parent, uint32_t t)
{
    while (parent[t] != t) {
        parent[t] = parent[parent[t]];
        t = parent[t];
    }
    return t;
}

mb_result mb_mesh_uv_islands(const mb_mesh *mesh, uint32_t *island, uint32_t *count, mb_error *err)
{
    const size_t n = mesh->triangle_count;
    if (!mesh->uvs)
        return mb_error_set(err, MB_ERR_USAGE, "uv islands: the mesh has no UVs");
    if (n >= UINT32_MAX)
        return mb_error_set(err, MB_ERR_USAGE, "uv islands: too many triangles");
    uv_edge *edges = malloc(3 * n * sizeof *edges);
    uint32_t *parent = malloc(n * sizeof *parent);
    if ((n && !edges) || (n && !parent)) {
        free(edges);
        free(parent);
        return mb_error_set(err, MB_ERR_NOMEM, "uv islands: out of memory for %zu triangles", n);
    }
    for (size_t t = 0; t < n; ++t) {
        parent[t] = (uint32_t)t;
        const float *uv = mesh->uvs + 6 * t;
        for (int e = 0; e < 3; ++e) {
            const float *a = uv + 2 * e, *b = uv + 2 * ((e + 1) % 3);
            uint32_t ka[2] = {uv_bits(a[0]), uv_bits(a[1])}, kb[2] = {uv_bits(b[0]), uv_bits(b[1])};
            int swap = ka[0] > kb[0] || (ka[0] == kb[0] && ka[1] > kb[1]);
            uv_edge *ed = &edges[3 * t + (size_t)e];
            ed->key[0] = swap ? kb[0] : ka[0];
            ed->key[1] = swap ? kb[1] : ka[1];
            ed->key[2] = swap ? ka[0] : kb[0];
            ed->key[3] = swap ? ka[1] : kb[1];
            ed->triangle = (uint32_t)t;
        }
    }
    qsort(edges, 3 * n, sizeof *edges, edge_compare);
    for (size_t i = 1; i < 3 * n; ++i) {
        if (memcmp(edges[i].key, edges[i - 1].key, sizeof edges[i].key))
            continue;
        uint32_t ra = find_root(parent, edges[i].triangle), rb = find_root(parent, edges[i - 1].triangle);
        if (ra != rb) /* the lower root wins: labels do not depend on the order of unions */
            parent[ra > rb ? ra : rb] = ra < rb ? ra : rb;
    }
    /* Roots are each island's lowest triangle, so numbering roots in triangle order numbers
     * islands by their lowest triangle. */
    uint32_t islands = 0;
    for (size_t t = 0; t < n; ++t) {
        uint32_t r = find_root(parent, (uint32_t)t);
        island[t] = r == t ? islands++ : island[r];
    }
    free(edges);
    free(parent);
    if (count)
        *count = islands;
    return MB_OK;
}
