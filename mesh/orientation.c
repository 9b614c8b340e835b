/* orientation.c - which parts of a mesh are closed, and which of those are inside out.
 *
 * A part is a set of triangles connected through welded vertices (shared positions). A triangle
 * faces the way its shading normal says: a file's normals decide, where it has them (the bake
 * turns each hit's geometric normal to the shading normal's side), else its winding. A part is
 * closed when every one of its welded edges is used by exactly two of its triangles, once in each
 * direction as they face: a watertight surface turned one way throughout. Only then is its
 * orientation a fact of its shape: the volume it encloses (the divergence theorem over its
 * triangles as they face, taken about one of its own vertices so that a part far from the origin
 * keeps its digits) is positive when they face outward and negative when they face in. Open
 * parts (a scan, a floating panel, a well cut from a plane) and parts whose triangles face both
 * ways are never called inside out: their shape does not tell their inside from their outside. */
#include "mesh/orientation.h"
#include "mesh/weld.h"

#include <stdlib.h>
#include <string.h>

static uint32_t find_root(uint32_t *parent, uint32_t v)
{
    while (parent[v] != v) {
        parent[v] = parent[parent[v]];
        v = parent[v];
    }
    return v;
}

/* One use of a welded edge by a triangle: the other endpoint, and whether the triangle, as it
 * faces, runs it from the bucket's (smaller) endpoint to the other (0) or back (1). */
typedef struct edge_use {
    uint32_t other;
    uint32_t backward;
} edge_use;

static void sort_uses(edge_use *u, size_t n)
{
    for (size_t i = 1; i < n; ++i) {
        edge_use x = u[i];
        size_t j = i;
        for (; j > 0 && (u[j - 1].other > x.other || (u[j - 1].other == x.other && u[j - 1].backward > x.backward)); --j)
            u[j] = u[j - 1];
        u[j] = x;
    }
}

/* A triangle two of whose corners weld into one (a pole of a UV sphere): no edges, no area. */
static int collapsed(const uint32_t *canon, const uint32_t *idx)
{
    const uint32_t a = canon[idx[0]], b = canon[idx[1]], c = canon[idx[2]];
    return a == b || b == c || c == a;
}

/* 1 when triangle t's shading normal (the file's vertex or face normals) points against its
 * winding's normal, so that it faces the other way; 0 without normals. */
static int faces_against_winding(const mb_mesh *m, size_t t)
{
    const uint32_t *idx = m->indices + 3 * t;
    double e1[3], e2[3], n[3] = {0, 0, 0};
    for (int c = 0; c < 3; ++c) {
        e1[c] = m->positions[3 * (size_t)idx[1] + c] - m->positions[3 * (size_t)idx[0] + c];
        e2[c] = m->positions[3 * (size_t)idx[2] + c] - m->positions[3 * (size_t)idx[0] + c];
    }
    if (m->normals)
        for (int k = 0; k < 3; ++k)
            for (int c = 0; c < 3; ++c)
                n[c] += m->normals[3 * (size_t)idx[k] + c];
    else if (m->face_normals)
        for (int c = 0; c < 3; ++c)
            n[c] = m->face_normals[3 * t + c];
    const double w[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    return w[0] * n[0] + w[1] * n[1] + w[2] * n[2] < 0;
}

mb_result mb_mesh_part_orientation(const mb_mesh *mesh, uint8_t *state, size_t *closed, size_t *inside_out,
                                   mb_error *err)
{
    const size_t nv = mesh->vertex_count, nt = mesh->triangle_count;
    *closed = *inside_out = 0;
    memset(state, MB_PART_OPEN, nt);
    if (!nt || !nv)
        return MB_OK;
    uint32_t *canon = malloc(nv * sizeof *canon), *parent = malloc(nv * sizeof *parent);
    size_t *offsets = calloc(nv + 1, sizeof *offsets);
    edge_use *uses = malloc(3 * nt * sizeof *uses);
    uint8_t *against = malloc(nt);               /* per triangle: faces against its winding */
    uint8_t *open = calloc(nv, 1);               /* per part root: not closed, or facing both ways */
    double *volume = calloc(nv, sizeof *volume); /* per part root: 6 x the signed volume */
    mb_result r = MB_OK;
    if (!canon || !parent || !offsets || !uses || !against || !open || !volume) {
        r = mb_error_set(err, MB_ERR_NOMEM, "out of memory finding the inside-out parts of %zu triangles", nt);
        goto done;
    }
    if ((r = mb_weld_positions(mesh->positions, nv, canon, err)) != MB_OK)
        goto done;
    for (size_t v = 0; v < nv; ++v)
        parent[v] = (uint32_t)v;
    for (size_t t = 0; t < nt; ++t) {
        against[t] = (uint8_t)faces_against_winding(mesh, t);
        const uint32_t a = find_root(parent, canon[mesh->indices[3 * t]]);
        for (int j = 1; j < 3; ++j) {
            const uint32_t b = find_root(parent, canon[mesh->indices[3 * t + j]]);
            if (a != b) /* the lower root wins: deterministic */
                parent[a < b ? b : a] = a < b ? a : b;
        }
    }
    /* Directed edges bucketed by their smaller welded endpoint (CSR, as analysis.c counts them). */
    for (int pass = 0; pass < 2; ++pass) {
        for (size_t t = 0; t < nt; ++t)
            for (int j = 0; j < 3 && !collapsed(canon, mesh->indices + 3 * t); ++j) {
                const uint32_t a = canon[mesh->indices[3 * t + j]], b = canon[mesh->indices[3 * t + (j + 1) % 3]];
                if (pass == 0)
                    ++offsets[(a < b ? a : b) + 1];
                else
                    uses[offsets[a < b ? a : b]++] = (edge_use){a < b ? b : a, (uint32_t)((a > b) ^ against[t])};
            }
        if (pass == 0)
            for (size_t v = 0; v < nv; ++v)
                offsets[v + 1] += offsets[v];
    }
    for (size_t v = nv; v > 0; --v) /* the fill moved each offset to its bucket's end */
        offsets[v] = offsets[v - 1];
    offsets[0] = 0;
    for (size_t v = 0; v < nv; ++v) {
        edge_use *bucket = uses + offsets[v];
        const size_t n = offsets[v + 1] - offsets[v];
        sort_uses(bucket, n);
        for (size_t i = 0; i < n;) {
            size_t j = i;
            while (j < n && bucket[j].other == bucket[i].other)
                ++j;
            if (j - i != 2 || bucket[i].backward == bucket[i + 1].backward)
                open[find_root(parent, (uint32_t)v)] = 1;
            i = j;
        }
    }
    for (size_t t = 0; t < nt; ++t) {
        const uint32_t *idx = mesh->indices + 3 * t;
        const uint32_t root = find_root(parent, canon[idx[0]]);
        const double *o = mesh->positions + 3 * (size_t)root; /* the part's own origin */
        double p[3][3];
        for (int k = 0; k < 3; ++k)
            for (int c = 0; c < 3; ++c)
                p[k][c] = mesh->positions[3 * (size_t)idx[k] + c] - o[c];
        const double triple = p[0][0] * (p[1][1] * p[2][2] - p[1][2] * p[2][1]) -
                              p[0][1] * (p[1][0] * p[2][2] - p[1][2] * p[2][0]) +
                              p[0][2] * (p[1][0] * p[2][1] - p[1][1] * p[2][0]);
        volume[root] += against[t] ? -triple : triple;
    }
    for (size_t t = 0; t < nt; ++t) {
        const uint32_t root = find_root(parent, canon[mesh->indices[3 * t]]);
        if (open[root])
            continue;
        state[t] = volume[root] < 0 ? MB_PART_INSIDE_OUT : MB_PART_OUTWARD;
        ++*closed;
        *inside_out += state[t] == MB_PART_INSIDE_OUT;
    }
done:
    free(canon);
    free(parent);
    free(offsets);
    free(uses);
    free(against);
    free(open);
    free(volume);
    return r;
}
