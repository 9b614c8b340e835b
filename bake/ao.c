/* ao.c - the AO pass: visibility rays from a high-poly hit. */
#include "bake/ao.h"

#include <math.h>
#include <string.h>

static inline float float_from_bits(int32_t i)
{
    float f;
    memcpy(&f, &i, sizeof f);
    return f;
}

static inline int32_t bits_from_float(float f)
{
    int32_t i;
    memcpy(&i, &f, sizeof i);
    return i;
}

void mb_offset_ray_origin(const float p[3], const float n[3], float out[3])
{
    const float origin = 1.0f / 32.0f, float_scale = 1.0f / 65536.0f, int_scale = 256.0f;
    for (int c = 0; c < 3; ++c) {
        int32_t of = (int32_t)(int_scale * n[c]);
        /* Moving the bit pattern moves by ulps: away from zero adds for positive values. */
        float pi = float_from_bits(bits_from_float(p[c]) + (p[c] < 0 ? -of : of));
        out[c] = fabsf(p[c]) < origin ? p[c] + float_scale * n[c] : pi;
    }
}

void mb_ao_direction(const mb_surface_hit *hit, const float t[3], const float b[3],
                     const float uv[2], float dir[3])
{
    float l[3];
    mb_cosine_hemisphere(uv, l);
    const float *ns = hit->shading_normal, *ng = hit->geometric_normal;
    for (int c = 0; c < 3; ++c)
        dir[c] = l[0] * t[c] + l[1] * b[c] + l[2] * ns[c];
    float dg = dir[0] * ng[0] + dir[1] * ng[1] + dir[2] * ng[2];
    if (dg < 0)
        for (int c = 0; c < 3; ++c)
            dir[c] -= 2.0f * dg * ng[c];
}

uint32_t mb_ao_trace(const mb_ao_tracer *t, const mb_surface_hit *hit, uint64_t texel,
                     uint32_t first, uint32_t count, uint32_t total)
{
    float tangent[3], bitangent[3], org[3];
    mb_orthonormal_basis(hit->shading_normal, tangent, bitangent);
    mb_offset_ray_origin(hit->position, hit->geometric_normal, org);
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    uint32_t open = 0;
    for (uint32_t i = first; i < first + count; ++i) {
        float uv[2], dir[3];
        t->sampler->point(t->sampler, texel, i, total, uv);
        mb_ao_direction(hit, tangent, bitangent, uv, dir);
        struct RTCRay ray; /* RTC_ALIGN(16) by declaration */
        ray.org_x = org[0], ray.org_y = org[1], ray.org_z = org[2];
        ray.dir_x = dir[0], ray.dir_y = dir[1], ray.dir_z = dir[2];
        ray.tnear = 0.0f; /* the offset origin already clears the surface */
        ray.tfar = t->distance;
        ray.time = 0.0f;
        ray.mask = 0xffffffffu;
        ray.id = 0;
        ray.flags = 0;
        rtcOccluded1(t->scene->scene, &ctx, &ray);
        open += ray.tfar >= 0.0f; /* -inf on a hit */
    }
    return open;
}
