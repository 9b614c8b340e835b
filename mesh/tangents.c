/* tangents.c - MikkTSpace-compatible per-corner tangents; the contract and the known limits
 * against the reference implementation are in tangents.h. */
#include "mesh/tangents.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* What decides which corners share a tangent: position, normal and UV, canonicalised (no NaN,
 * no -0) so that equal values compare equal bit for bit. Orientation is kept apart. */
typedef struct corner_key {
    double position[3];
    float normal[3];
    float uv[2];
} corner_key;

static double canon_d(double x) { return (x == x && x != 0) ? x : 0.0; }
static float canon_f(float x) { return (x == x && x != 0) ? x : 0.0f; }

static uint64_t mix64(uint64_t h, uint64_t x)
{
    h ^= x * 0x9e3779b97f4a7c15ull;
    return (h << 27 | h >> 37) * 0xff51afd7ed558ccdull;
}

/* The key's 44 bytes as five 64-bit words and one 32-bit word, mixed and finalised. */
static uint64_t hash_key(const corner_key *k)
{
    uint64_t w[6] = {0, 0, 0, 0, 0, 0};
    memcpy(w, k, sizeof *k);
    uint64_t h = 0x243f6a8885a308d3ull;
    for (int i = 0; i < 6; ++i)
        h = mix64(h, w[i]);
    h ^= h >> 33;
    h *= 0xc4ceb9fe1a85ec53ull;
    h ^= h >> 33;
    return h;
}

static double dot3(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static int normalize3(double *v)
{
    double l = sqrt(dot3(v, v));
    if (!(l > 1e-300) || !isfinite(l))
        return 0;
    v[0] /= l, v[1] /= l, v[2] /= l;
    return 1;
}

/* v minus its component along unit n. */
static void project_out(double *v, const double *n)
{
    double d = dot3(v, n);
    for (int i = 0; i < 3; ++i)
        v[i] -= d * n[i];
}

/* A unit vector orthogonal to unit n: n crossed with the axis it is least aligned with. */
static void any_orthogonal(const double *n, double *t)
{
    double ax = fabs(n[0]), ay = fabs(n[1]), az = fabs(n[2]);
    double e[3] = {0, 0, 0};
    e[ax <= ay && ax <= az ? 0 : (ay <= az ? 1 : 2)] = 1;
    t[0] = n[1] * e[2] - n[2] * e[1];
    t[1] = n[2] * e[0] - n[0] * e[2];
    t[2] = n[0] * e[1] - n[1] * e[0];
    if (!normalize3(t))
        t[0] = 1, t[1] = 0, t[2] = 0;
}

/* Unit normal of corner k of triangle t: the given one, else the face normal, else +Z. */
static void corner_normal(const mb_mesh *mesh, const float *corner_normals, size_t t, int k, double *n)
{
    size_t c = 3 * t + (size_t)k;
    for (int i = 0; i < 3; ++i)
        n[i] = corner_normals[3 * c + (size_t)i];
    if (normalize3(n))
        return;
    const double *p0 = mesh->positions + 3 * (size_t)mesh->indices[3 * t];
    const double *p1 = mesh->positions + 3 * (size_t)mesh->indices[3 * t + 1];
    const double *p2 = mesh->positions + 3 * (size_t)mesh->indices[3 * t + 2];
    double d1[3], d2[3];
    for (int i = 0; i < 3; ++i)
        d1[i] = p1[i] - p0[i], d2[i] = p2[i] - p0[i];
    n[0] = d1[1] * d2[2] - d1[2] * d2[1];
    n[1] = d1[2] * d2[0] - d1[0] * d2[2];
    n[2] = d1[0] * d2[1] - d1[1] * d2[0];
    if (!normalize3(n))
        n[0] = 0, n[1] = 0, n[2] = 1;
}

mb_result mb_mesh_corner_tangents(const mb_mesh *mesh, const float *corner_normals, float *out,
                                  mb_error *err)
{
    return mb_mesh_corner_tangents_of(mesh, mesh ? mesh->uvs : NULL, corner_normals, out, err);
}

mb_result mb_mesh_corner_tangents_of(const mb_mesh *mesh, const float *uvs, const float *corner_normals, float *out,
                                     mb_error *err)
{
    if (!mesh || !uvs || !corner_normals || !out)
        return mb_error_set(err, MB_ERR_USAGE, "tangents: the mesh needs UVs and corner normals");
    const size_t nt = mesh->triangle_count, nc = 3 * nt;
    if (nc >= UINT32_MAX / 2)
        return mb_error_set(err, MB_ERR_USAGE, "tangents: %zu triangles exceed the 32-bit corner limit", nt);
    for (size_t c = 0; c < nc; ++c)
        if (mesh->indices[c] >= mesh->vertex_count)
            return mb_error_set(err, MB_ERR_USAGE, "tangents: triangle %zu uses vertex %u of %zu", c / 3,
                                (unsigned)mesh->indices[c], mesh->vertex_count);
    size_t slots = 16;
    while (slots < 2 * nc)
        slots *= 2;
    /* Per corner: its group and orientation. Per group (at most one per corner, usually about
     * one per vertex; pages of the unused tail are never touched): its key and its sums by
     * orientation (mirrored, degenerate, preserving) plus two validity flags. */
    uint32_t *table = calloc(slots, sizeof *table); /* group + 1, 0 = empty */
    uint32_t *group = malloc((nc ? nc : 1) * sizeof *group);
    signed char *orient = malloc(nc ? nc : 1);
    corner_key *keys = malloc((nc ? nc : 1) * sizeof *keys);
    double *sum = calloc(nc ? 11 * nc : 1, sizeof *sum);
    if (!table || !group || !orient || !keys || !sum) {
        free(table), free(group), free(orient), free(keys), free(sum);
        return mb_error_set(err, MB_ERR_NOMEM, "tangents: out of memory for %zu triangles", nt);
    }
    size_t groups = 0;

    for (size_t t = 0; t < nt; ++t) {
        const double *p[3];
        const float *uv = uvs + 6 * t;
        for (int k = 0; k < 3; ++k)
            p[k] = mesh->positions + 3 * (size_t)mesh->indices[3 * t + (size_t)k];
        double d1[3], d2[3];
        for (int i = 0; i < 3; ++i)
            d1[i] = p[1][i] - p[0][i], d2[i] = p[2][i] - p[0][i];
        /* MikkTSpace works in OpenGL's v-up texture space: s = u, t = -v (glTF's v grows down). */
        double s1 = (double)uv[2] - uv[0], t1 = -((double)uv[3] - uv[1]);
        double s2 = (double)uv[4] - uv[0], t2 = -((double)uv[5] - uv[1]);
        double area2 = s1 * t2 - t1 * s2; /* signed, twice the UV area */
        /* dP/ds up to a positive factor, with the orientation sign folded in (MikkTSpace eq. 18). */
        double os[3];
        for (int i = 0; i < 3; ++i)
            os[i] = t2 * d1[i] - t1 * d2[i];
        int orientation = 0;
        if (fabs(area2) > DBL_MIN && isfinite(area2) && normalize3(os)) {
            orientation = area2 > 0 ? 1 : -1;
            for (int i = 0; i < 3; ++i)
                os[i] *= orientation;
        }
        for (int k = 0; k < 3; ++k) {
            size_t c = 3 * t + (size_t)k;
            double n[3], w[3] = {0, 0, 0};
            corner_normal(mesh, corner_normals, t, k, n);
            if (orientation) {
                double v[3] = {os[0], os[1], os[2]};
                project_out(v, n);
                /* The corner angle, measured in the normal's plane as MikkTSpace does. */
                double e1[3], e2[3];
                const double *q0 = p[k], *q1 = p[(k + 1) % 3], *q2 = p[(k + 2) % 3];
                for (int i = 0; i < 3; ++i)
                    e1[i] = q1[i] - q0[i], e2[i] = q2[i] - q0[i];
                project_out(e1, n);
                project_out(e2, n);
                if (normalize3(v) && normalize3(e1) && normalize3(e2)) {
                    double cosa = dot3(e1, e2);
                    double angle = acos(cosa < -1 ? -1 : (cosa > 1 ? 1 : cosa));
                    for (int i = 0; i < 3; ++i)
                        w[i] = angle * v[i];
                }
            }
            corner_key key;
            memset(&key, 0, sizeof key); /* no padding today, but hashing reads every byte */
            for (int i = 0; i < 3; ++i)
                key.position[i] = canon_d(p[k][i]);
            for (int i = 0; i < 3; ++i)
                key.normal[i] = canon_f(corner_normals[3 * c + (size_t)i]);
            key.uv[0] = canon_f(uvs[2 * c]);
            key.uv[1] = canon_f(uvs[2 * c + 1]);
            /* Linear probing; groups are numbered in order of first appearance and summed in
             * corner order, so nothing depends on the hash but the speed. */
            size_t at = (size_t)hash_key(&key) & (slots - 1);
            uint32_t g;
            for (;;) {
                if (table[at] == 0) {
                    g = (uint32_t)groups++;
                    table[at] = g + 1;
                    keys[g] = key;
                    break;
                }
                g = table[at] - 1;
                if (memcmp(keys + g, &key, sizeof key) == 0)
                    break;
                at = (at + 1) & (slots - 1);
            }
            group[c] = g;
            orient[c] = (signed char)orientation;
            double *sg = sum + 11 * (size_t)g + 3 * (size_t)(orientation + 1);
            sg[0] += w[0], sg[1] += w[1], sg[2] += w[2];
        }
    }
    free(table);
    free(keys);

    /* Normalise each group's sums once (slot 0 mirrored, slot 2 preserving; slot 1, degenerate,
     * only collects zeros), against the group's normal: Gram-Schmidt once more, since the sum
     * drifts by rounding. Flags at [9] and [10]. */
    uint8_t *done = calloc(groups ? groups : 1, 1);
    if (!done) {
        free(group), free(orient), free(sum);
        return mb_error_set(err, MB_ERR_NOMEM, "tangents: out of memory for %zu triangles", nt);
    }
    for (size_t c = 0; c < nc; ++c) {
        size_t g = group[c];
        if (done[g])
            continue;
        done[g] = 1;
        double n[3], *sg = sum + 11 * g;
        corner_normal(mesh, corner_normals, c / 3, (int)(c % 3), n);
        project_out(sg, n);
        sg[9] = normalize3(sg);
        project_out(sg + 6, n);
        sg[10] = normalize3(sg + 6);
    }
    free(done);
    for (size_t c = 0; c < nc; ++c) {
        const double *sg = sum + 11 * (size_t)group[c];
        int ok_mirrored = sg[9] != 0, ok_preserving = sg[10] != 0;
        /* A degenerate corner borrows its vertex's frame, preferring the preserving one. */
        int o = orient[c];
        if (o == 0)
            o = ok_preserving ? 1 : (ok_mirrored ? -1 : 0);
        double n[3], t[3];
        corner_normal(mesh, corner_normals, c / 3, (int)(c % 3), n);
        float sign = o < 0 ? -1.0f : 1.0f;
        int have = (o > 0 && ok_preserving) || (o < 0 && ok_mirrored);
        if (have) {
            /* Per corner again: corners whose normal was zero share a key but fell back to
             * their own face normals. */
            memcpy(t, sg + (o > 0 ? 6 : 0), sizeof t);
            project_out(t, n);
            have = normalize3(t);
        }
        if (!have) {
            any_orthogonal(n, t);
            sign = 1.0f;
        }
        out[4 * c] = (float)t[0];
        out[4 * c + 1] = (float)t[1];
        out[4 * c + 2] = (float)t[2];
        out[4 * c + 3] = sign;
    }
    free(group), free(orient), free(sum);
    return MB_OK;
}

mb_result mb_mesh_corner_frames(const mb_mesh *mesh, float *corner_normals, float *corner_tangents,
                                mb_error *err)
{
    const size_t nt = mesh->triangle_count, nv = mesh->vertex_count;
    for (size_t c = 0; c < 3 * nt; ++c)
        if (mesh->indices[c] >= nv)
            return mb_error_set(err, MB_ERR_USAGE, "tangents: triangle %zu uses vertex %u of %zu", c / 3,
                                (unsigned)mesh->indices[c], nv);
    float *welded = NULL;
    const float *vertex_normals = mesh->normals;
    mb_result r = MB_OK;
    if (!vertex_normals) {
        welded = malloc((nv ? nv : 1) * 3 * sizeof *welded);
        r = welded ? mb_mesh_welded_normals(mesh, welded, err)
                   : mb_error_set(err, MB_ERR_NOMEM, "tangents: out of memory for %zu vertices", nv);
        vertex_normals = welded;
    }
    if (r == MB_OK) {
        for (size_t c = 0; c < 3 * nt; ++c)
            memcpy(corner_normals + 3 * c, vertex_normals + 3 * (size_t)mesh->indices[c], 3 * sizeof(float));
        r = mb_mesh_corner_tangents(mesh, corner_normals, corner_tangents, err);
    }
    free(welded);
    return r;
}
