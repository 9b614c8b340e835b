/* hit_texture.c - a high-poly texture's value at a projection or footprint hit, filtered over
 * that sample position's own footprint on the texture (contract: pass.h, mb_hit_texture_value).
 *
 * The footprint: the texel's UV square, divided among the texel's N sample positions (a square
 * of 1 / sqrt(N) of its side each), carried onto the low poly's surface by the low triangle's
 * UV-to-surface Jacobian, onto the high triangle's plane (orthogonally) and into the texture's
 * UV by the high triangle's surface-to-UV Jacobian. So a texel's positions together cover its
 * footprint once: a texture finer than a position is averaged, not aliased. */
#include "bake/pass.h"

#include "bake/budget.h"

#include <math.h>
#include <stdlib.h>

mb_result mb_hit_textures_open(const mb_bake_setup *setup, mb_hit_textures *out, mb_error *err)
{
    mb_bake_textures *shared = setup->textures;
    atomic_init(&out->failed, 0);
    atomic_init(&out->failed_file, 0);
    if (!shared->system) {
        mb_result r = mb_texture_system_create(setup->high, &shared->owned, err);
        if (r != MB_OK)
            return r;
        shared->system = shared->owned;
    }
    out->system = shared->system;
    return MB_OK;
}

mb_result mb_hit_textures_reserve(const mb_bake_setup *setup, const mb_texture_ref *ref, mb_error *err)
{
    mb_bake_textures *shared = setup->textures;
    const mb_mesh *high = setup->high;
    if (!ref->file || (size_t)ref->file > high->texture_file_count)
        return MB_OK;
    if (!shared->decoded && !(shared->decoded = calloc(high->texture_file_count, 1)))
        return mb_error_set(err, MB_ERR_NOMEM, "textures: out of memory");
    const uint8_t decoding = ref->srgb ? 2 : ref->unit_vectors ? 4 : 1;
    uint8_t *seen = &shared->decoded[ref->file - 1];
    if (*seen & decoding)
        return MB_OK;
    *seen |= decoding;
    int w, h, c;
    if (!mb_texture_system_image_size(shared->system, ref->file, &w, &h, &c))
        return MB_OK; /* no header read: the lookups report the image */
    shared->bytes += mb_budget_texture_bytes(w, h, c);
    /* the largest image counted so far, which the message names */
    uint64_t largest = 0;
    int lw = 0, lh = 0, lc = 0;
    size_t lf = 0;
    for (size_t f = 0; f < high->texture_file_count; ++f) {
        int fw, fh, fc;
        if (!shared->decoded[f] || !mb_texture_system_image_size(shared->system, (int)f + 1, &fw, &fh, &fc))
            continue;
        const uint64_t b = mb_budget_texture_bytes(fw, fh, fc);
        if (b > largest)
            largest = b, lw = fw, lh = fh, lc = fc, lf = f;
    }
    const uint64_t need = mb_budget_textures_bytes(shared->bytes, largest), avail = mb_memory_available();
    if (need <= avail)
        return MB_OK;
    const double gib = 1024.0 * 1024.0 * 1024.0;
    return mb_error_set(err, MB_ERR_NOMEM, "%s (%dx%d, %d channel%s): the high poly's textures need about %.2f GiB "
                        "decoded, %.2f GiB available", high->texture_files[lf], lw, lh, lc, lc == 1 ? "" : "s",
                        (double)need / gib, (double)avail / gib);
}

mb_result mb_hit_textures_finish(const mb_bake_setup *setup, mb_hit_textures *t, mb_error *err)
{
    const uint64_t failed = t ? atomic_load(&t->failed) : 0;
    if (!failed)
        return MB_OK;
    return mb_error_set(err, MB_ERR_INPUT, "%s: %llu texture lookups failed: the image could not be read",
                        setup->high->texture_files[atomic_load(&t->failed_file) - 1], (unsigned long long)failed);
}

/* The low poly's surface per unit of its UV at the sample: dp_du, dp_dv (zero where the UV
 * triangle is degenerate). */
static void low_jacobian(const mb_mesh *low, uint32_t t, double dp_du[3], double dp_dv[3])
{
    const uint32_t *c = low->indices + 3 * (size_t)t;
    const float *uv = low->uvs + 6 * (size_t)t;
    const double d1[2] = {uv[2] - uv[0], uv[3] - uv[1]}, d2[2] = {uv[4] - uv[0], uv[5] - uv[1]};
    const double det = d1[0] * d2[1] - d2[0] * d1[1];
    for (int k = 0; k < 3; ++k) {
        const double p0 = low->positions[3 * c[0] + k];
        const double e1 = low->positions[3 * c[1] + k] - p0, e2 = low->positions[3 * c[2] + k] - p0;
        dp_du[k] = det != 0 ? (e1 * d2[1] - e2 * d1[1]) / det : 0;
        dp_dv[k] = det != 0 ? (e2 * d1[0] - e1 * d2[0]) / det : 0;
    }
}

/* Where a surface vector lands in the high triangle's UV set (its orthogonal projection onto
 * the triangle's plane, in the triangle's edge coordinates, times the UV edges). */
static void to_high_uv(const double f1[3], const double f2[3], const double g[3], const double uv_edges[4],
                       const double v[3], double out[2])
{
    const double b1 = f1[0] * v[0] + f1[1] * v[1] + f1[2] * v[2], b2 = f2[0] * v[0] + f2[1] * v[1] + f2[2] * v[2];
    const double det = g[0] * g[2] - g[1] * g[1];
    const double alpha = det > 0 ? (g[2] * b1 - g[1] * b2) / det : 0, beta = det > 0 ? (g[0] * b2 - g[1] * b1) / det : 0;
    out[0] = alpha * uv_edges[0] + beta * uv_edges[2];
    out[1] = alpha * uv_edges[1] + beta * uv_edges[3];
}

void mb_hit_texture_value(const mb_bake_setup *setup, mb_hit_textures *t, double position_side,
                          const mb_texel_sample *low, const mb_surface_hit *hit, const mb_texture_ref *ref, int n,
                          float *out)
{
    const mb_mesh *high = setup->high;
    double dp_du[3], dp_dv[3];
    low_jacobian(setup->low, low->triangle, dp_du, dp_dv);
    const double sx = position_side / setup->resolved->width, sy = position_side / setup->resolved->height;
    const double a[3] = {dp_du[0] * sx, dp_du[1] * sx, dp_du[2] * sx}, b[3] = {dp_dv[0] * sy, dp_dv[1] * sy,
                                                                                dp_dv[2] * sy};
    const uint32_t tri = hit->triangle, *c = high->indices + 3 * (size_t)tri;
    double f1[3], f2[3];
    for (int k = 0; k < 3; ++k) {
        const double q0 = high->positions[3 * c[0] + k];
        f1[k] = high->positions[3 * c[1] + k] - q0;
        f2[k] = high->positions[3 * c[2] + k] - q0;
    }
    const double g[3] = {f1[0] * f1[0] + f1[1] * f1[1] + f1[2] * f1[2], f1[0] * f2[0] + f1[1] * f2[1] + f1[2] * f2[2],
                         f2[0] * f2[0] + f2[1] * f2[1] + f2[2] * f2[2]};
    const float *uv = high->texcoords[ref->texcoord] + 6 * (size_t)tri;
    const double uv_edges[4] = {uv[2] - uv[0], uv[3] - uv[1], uv[4] - uv[0], uv[5] - uv[1]};
    double w[3], du[2], dv[2];
    mb_hit_weights(hit, w);
    to_high_uv(f1, f2, g, uv_edges, a, du);
    to_high_uv(f1, f2, g, uv_edges, b, dv);
    const double u0 = w[0] * uv[0] + w[1] * uv[2] + w[2] * uv[4], v0 = w[0] * uv[1] + w[1] * uv[3] + w[2] * uv[5];
    static const float identity[6] = {1, 0, 0, 0, 1, 0};
    const float *m = ref->has_transform ? ref->transform : identity;
    const float s = (float)(m[0] * u0 + m[1] * v0 + m[2]), tt = (float)(m[3] * u0 + m[4] * v0 + m[5]);
    if (!mb_texture_lookup(t->system, ref, s, tt, (float)(m[0] * du[0] + m[1] * du[1]),
                           (float)(m[3] * du[0] + m[4] * du[1]), (float)(m[0] * dv[0] + m[1] * dv[1]),
                           (float)(m[3] * dv[0] + m[4] * dv[1]), n, out)) {
        atomic_fetch_add_explicit(&t->failed, 1, memory_order_relaxed);
        atomic_store_explicit(&t->failed_file, ref->file, memory_order_relaxed);
    }
}
