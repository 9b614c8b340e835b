/* analysis.c - facts about a mesh (bounds, attributes, defects, edge topology) and per-vertex
 * normals, with and without welding vertices that share a position.
 *
 * Welding is by exact position (bit-equal after folding -0 into +0) through a hash table, so
 * it is linear-time and deterministic: every vertex maps to the lowest-index vertex at its
 * position. Edge counts bucket each welded edge by its smaller endpoint (CSR), so memory stays
 * at one 32-bit word per edge instead of a sorted array of 64-bit keys. Faces that do not fit a
 * manifold surface are counted by OpenMesh's halfedge structure (mesh_openmesh.cpp), the one
 * place where its topology is worth building. */
#include "maskbake.h"
#include "mesh/mesh_openmesh.h"
#include "mesh/weld.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define MB_EMPTY UINT32_MAX

static uint64_t position_bits(double v)
{
    uint64_t b;
    v = v == 0.0 ? 0.0 : v; /* -0 and +0 are one position */
    memcpy(&b, &v, sizeof b);
    return b;
}

static uint64_t hash_position(const double *p)
{
    uint64_t h = 0x9E3779B97F4A7C15ull;
    for (int c = 0; c < 3; ++c) {
        h ^= position_bits(p[c]) + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
        h *= 0xff51afd7ed558ccdull;
        h ^= h >> 33;
    }
    return h;
}

mb_result mb_weld_positions(const double *positions, size_t count, uint32_t *canon, mb_error *err)
{
    size_t cap = 16;
    while (cap < 2 * count)
        cap <<= 1;
    uint32_t *table = malloc(cap * sizeof *table);
    if (!table)
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory welding %zu vertices", count);
    memset(table, 0xff, cap * sizeof *table);
    for (size_t v = 0; v < count; ++v) {
        const double *p = positions + 3 * v;
        size_t slot = (size_t)hash_position(p) & (cap - 1);
        for (;;) {
            uint32_t e = table[slot];
            if (e == MB_EMPTY) {
                table[slot] = (uint32_t)v;
                canon[v] = (uint32_t)v;
                break;
            }
            const double *q = positions + 3 * (size_t)e;
            if (p[0] == q[0] && p[1] == q[1] && p[2] == q[2]) {
                canon[v] = e;
                break;
            }
            slot = (slot + 1) & (cap - 1);
        }
    }
    free(table);
    return MB_OK;
}

/* Stats and normals read positions through indices: refuse what would read out of bounds. */
static mb_result check_readable(const mb_mesh *mesh, mb_error *err)
{
    if (mesh->vertex_count > UINT32_MAX - 1)
        return mb_error_set(err, MB_ERR_INPUT, "mesh has too many vertices (%zu)", mesh->vertex_count);
    for (size_t i = 0; i < 3 * mesh->triangle_count; ++i)
        if (mesh->indices[i] >= mesh->vertex_count)
            return mb_error_set(err, MB_ERR_INPUT, "triangle %zu uses vertex %u of %zu", i / 3,
                                (unsigned)mesh->indices[i], mesh->vertex_count);
    for (size_t i = 0; i < 3 * mesh->vertex_count; ++i)
        if (!isfinite(mesh->positions[i]))
            return mb_error_set(err, MB_ERR_INPUT, "vertex %zu has a non-finite coordinate", i / 3);
    return MB_OK;
}

double mb_mesh_bounds(const mb_mesh *mesh, double lo[3], double hi[3])
{
    for (int c = 0; c < 3; ++c) {
        lo[c] = mesh->vertex_count ? INFINITY : 0.0;
        hi[c] = mesh->vertex_count ? -INFINITY : 0.0;
    }
    for (size_t v = 0; v < mesh->vertex_count; ++v)
        for (int c = 0; c < 3; ++c) {
            double x = mesh->positions[3 * v + c];
            lo[c] = x < lo[c] ? x : lo[c];
            hi[c] = x > hi[c] ? x : hi[c];
        }
    double d2 = 0;
    for (int c = 0; c < 3; ++c)
        d2 += (hi[c] - lo[c]) * (hi[c] - lo[c]);
    return sqrt(d2);
}

/* Twice the area vector of triangle t. */
static void triangle_cross(const mb_mesh *mesh, size_t t, double n[3])
{
    const double *p0 = mesh->positions + 3 * (size_t)mesh->indices[3 * t];
    const double *p1 = mesh->positions + 3 * (size_t)mesh->indices[3 * t + 1];
    const double *p2 = mesh->positions + 3 * (size_t)mesh->indices[3 * t + 2];
    double a[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
    double b[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
    n[0] = a[1] * b[2] - a[2] * b[1];
    n[1] = a[2] * b[0] - a[0] * b[2];
    n[2] = a[0] * b[1] - a[1] * b[0];
}

/* The 3D degeneracy rule of mb_mesh_stats: area <= 1e-12 * diagonal^2. */
static int is_degenerate(const double cross[3], double diagonal)
{
    double area = 0.5 * sqrt(cross[0] * cross[0] + cross[1] * cross[1] + cross[2] * cross[2]);
    return !(area > 1e-12 * diagonal * diagonal);
}

static int cmp_u32(const void *a, const void *b)
{
    uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return (x > y) - (x < y);
}

static void sort_small(uint32_t *v, size_t n)
{
    if (n > 24) {
        qsort(v, n, sizeof *v, cmp_u32);
        return;
    }
    for (size_t i = 1; i < n; ++i) {
        uint32_t x = v[i];
        size_t j = i;
        for (; j > 0 && v[j - 1] > x; --j)
            v[j] = v[j - 1];
        v[j] = x;
    }
}

/* Counts undirected welded edges used by one triangle and by more than two. Edges that collapse
 * to a point under welding are not edges. */
static mb_result count_edges(const mb_mesh *mesh, const uint32_t *canon, size_t *boundary,
                             size_t *nonmanifold, mb_error *err)
{
    size_t nv = mesh->vertex_count, nt = mesh->triangle_count;
    *boundary = *nonmanifold = 0;
    size_t *offsets = calloc(nv + 1, sizeof *offsets);
    uint32_t *other = malloc((nt ? 3 * nt : 1) * sizeof *other);
    if (!offsets || !other) {
        free(offsets);
        free(other);
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory counting the edges of %zu triangles", nt);
    }
    for (int pass = 0; pass < 2; ++pass) {
        for (size_t t = 0; t < nt; ++t)
            for (int j = 0; j < 3; ++j) {
                uint32_t a = canon[mesh->indices[3 * t + j]], b = canon[mesh->indices[3 * t + (j + 1) % 3]];
                if (a == b)
                    continue;
                uint32_t lo = a < b ? a : b, hi = a < b ? b : a;
                if (pass == 0)
                    ++offsets[lo + 1];
                else
                    other[offsets[lo]++] = hi;
            }
        if (pass == 0)
            for (size_t v = 0; v < nv; ++v)
                offsets[v + 1] += offsets[v];
        else /* the fill advanced each offset to its bucket's end: shift back */
            for (size_t v = nv; v > 0; --v)
                offsets[v] = offsets[v - 1];
        if (pass == 1)
            offsets[0] = 0;
    }
    for (size_t v = 0; v < nv; ++v) {
        uint32_t *bucket = other + offsets[v];
        size_t n = offsets[v + 1] - offsets[v];
        sort_small(bucket, n);
        for (size_t i = 0; i < n;) {
            size_t j = i;
            while (j < n && bucket[j] == bucket[i])
                ++j;
            if (j - i == 1)
                ++*boundary;
            else if (j - i > 2)
                ++*nonmanifold;
            i = j;
        }
    }
    free(offsets);
    free(other);
    return MB_OK;
}

size_t mb_mesh_uv_bounds(const mb_mesh *mesh, float uv_min[2], float uv_max[2])
{
    uv_min[0] = uv_min[1] = uv_max[0] = uv_max[1] = 0;
    if (!mesh->uvs || !mesh->triangle_count)
        return 0;
    float lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (size_t i = 0; i < 3 * mesh->triangle_count; ++i)
        for (int c = 0; c < 2; ++c) {
            float x = mesh->uvs[2 * i + c];
            lo[c] = x < lo[c] ? x : lo[c];
            hi[c] = x > hi[c] ? x : hi[c];
        }
    memcpy(uv_min, lo, sizeof lo);
    memcpy(uv_max, hi, sizeof hi);
    double du = (double)hi[0] - lo[0], dv = (double)hi[1] - lo[1];
    double uv_diag2 = du * du + dv * dv;
    size_t degenerate = 0;
    for (size_t t = 0; t < mesh->triangle_count; ++t) {
        const float *u = mesh->uvs + 6 * t;
        double area = 0.5 * fabs(((double)u[2] - u[0]) * ((double)u[5] - u[1]) -
                                 ((double)u[4] - u[0]) * ((double)u[3] - u[1]));
        degenerate += !(area > 1e-12 * uv_diag2);
    }
    return degenerate;
}

mb_result mb_mesh_compute_stats(const mb_mesh *mesh, mb_mesh_stats *stats, mb_error *err)
{
    memset(stats, 0, sizeof *stats);
    mb_result r = check_readable(mesh, err);
    if (r != MB_OK)
        return r;
    stats->triangles = mesh->triangle_count;
    stats->vertices = mesh->vertex_count;
    stats->has_uv = mesh->uvs != NULL;
    stats->has_normals = mesh->normals != NULL;
    stats->has_colors = mesh->colors != NULL;
    stats->material_count = mesh->material_count;
    stats->bbox_diagonal = mb_mesh_bounds(mesh, stats->bbox_min, stats->bbox_max);

    for (size_t t = 0; t < mesh->triangle_count; ++t) {
        double n[3];
        triangle_cross(mesh, t, n);
        stats->degenerate_triangles += (size_t)is_degenerate(n, stats->bbox_diagonal);
    }

    stats->degenerate_uv_triangles = mb_mesh_uv_bounds(mesh, stats->uv_min, stats->uv_max);

    uint32_t *canon = malloc((mesh->vertex_count ? mesh->vertex_count : 1) * sizeof *canon);
    if (!canon)
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory analysing %zu vertices", mesh->vertex_count);
    r = mb_weld_positions(mesh->positions, mesh->vertex_count, canon, err);
    if (r == MB_OK)
        r = count_edges(mesh, canon, &stats->boundary_edges, &stats->nonmanifold_edges, err);
    if (r == MB_OK)
        r = mb_openmesh_count_nonmanifold_faces(mesh, canon, &stats->nonmanifold_faces, err);
    free(canon);
    return r;
}

/* Angle-weighted normals accumulated per canon[v] (or per vertex when canon is NULL). */
static mb_result accumulate_normals(const mb_mesh *mesh, const uint32_t *canon, float *out, mb_error *err)
{
    size_t nv = mesh->vertex_count;
    double *acc = calloc(nv ? 3 * nv : 1, sizeof *acc);
    if (!acc)
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory computing normals of %zu vertices", nv);
    double lo[3], hi[3];
    double diagonal = mb_mesh_bounds(mesh, lo, hi);
    for (size_t t = 0; t < mesh->triangle_count; ++t) {
        double n[3];
        triangle_cross(mesh, t, n);
        if (is_degenerate(n, diagonal))
            continue; /* its direction is noise */
        double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        for (int c = 0; c < 3; ++c)
            n[c] /= len;
        for (int j = 0; j < 3; ++j) {
            const double *p = mesh->positions + 3 * (size_t)mesh->indices[3 * t + j];
            const double *a = mesh->positions + 3 * (size_t)mesh->indices[3 * t + (j + 1) % 3];
            const double *b = mesh->positions + 3 * (size_t)mesh->indices[3 * t + (j + 2) % 3];
            double e1[3] = {a[0] - p[0], a[1] - p[1], a[2] - p[2]};
            double e2[3] = {b[0] - p[0], b[1] - p[1], b[2] - p[2]};
            double cx = e1[1] * e2[2] - e1[2] * e2[1], cy = e1[2] * e2[0] - e1[0] * e2[2],
                   cz = e1[0] * e2[1] - e1[1] * e2[0];
            /* atan2 of |cross| and dot stays accurate for angles near 0 and pi, unlike acos. */
            double angle = atan2(sqrt(cx * cx + cy * cy + cz * cz), e1[0] * e2[0] + e1[1] * e2[1] + e1[2] * e2[2]);
            uint32_t v = mesh->indices[3 * t + j];
            size_t k = canon ? canon[v] : v;
            for (int c = 0; c < 3; ++c)
                acc[3 * k + c] += angle * n[c];
        }
    }
    for (size_t v = 0; v < nv; ++v) {
        const double *a = acc + 3 * (size_t)(canon ? canon[v] : v);
        double len = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
        if (len > 1e-300 && isfinite(len)) {
            for (int c = 0; c < 3; ++c)
                out[3 * v + c] = (float)(a[c] / len);
        } else {
            out[3 * v + 0] = 0.0f;
            out[3 * v + 1] = 1.0f;
            out[3 * v + 2] = 0.0f;
        }
    }
    free(acc);
    return MB_OK;
}

mb_result mb_mesh_welded_normals(const mb_mesh *mesh, float *out, mb_error *err)
{
    mb_result r = check_readable(mesh, err);
    if (r != MB_OK)
        return r;
    uint32_t *canon = malloc((mesh->vertex_count ? mesh->vertex_count : 1) * sizeof *canon);
    if (!canon)
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory welding %zu vertices", mesh->vertex_count);
    r = mb_weld_positions(mesh->positions, mesh->vertex_count, canon, err);
    if (r == MB_OK)
        r = accumulate_normals(mesh, canon, out, err);
    free(canon);
    return r;
}

mb_result mb_mesh_vertex_normals(const mb_mesh *mesh, float *out, mb_error *err)
{
    mb_result r = check_readable(mesh, err);
    if (r != MB_OK)
        return r;
    return accumulate_normals(mesh, NULL, out, err);
}
