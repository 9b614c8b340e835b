/* ao.c - the AO pass: visibility rays from a high-poly hit. */
#include "bake/ao.h"

#include <math.h>

/* 2^-15: see mb_offset_ray_origin in ao.h. */
#define MB_OFFSET_RELATIVE (1.0 / 32768.0)

void mb_offset_ray_origin(const float p[3], const float n[3], float extent, float out[3])
{
    const double d = MB_OFFSET_RELATIVE * (double)extent;
    for (int c = 0; c < 3; ++c)
        out[c] = (float)((double)p[c] + d * (double)n[c]);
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

/* Rays per rtcOccluded1M call: 16 texels of 64 rays, the best stream in bench_ao; sampler
 * points generated at a time. */
enum { MB_AO_STREAM = 1024, MB_AO_POINTS = 64 };

/* Traces rays[0..m) and counts each open one (no occluder) into open[its id]. */
static void occlude_stream(const mb_scene *scene, struct RTCIntersectContext *ctx, struct RTCRay *rays, uint32_t m,
                           uint32_t *open)
{
    rtcOccluded1M(scene->scene, ctx, rays, m, sizeof rays[0]);
    for (uint32_t k = 0; k < m; ++k)
        open[rays[k].id] += rays[k].tfar >= 0.0f; /* -inf on a hit */
}

void mb_ao_trace_runs(const mb_ao_tracer *t, const mb_ao_run *runs, uint32_t count, uint32_t *open)
{
    const float tfar = mb_scene_local_distance(t->scene, t->distance);
    /* Rays that share an origin (a run's), or start near each other (a row's runs), traced as
     * one incoherent stream: Embree repacks them into packets of the native width and walks the
     * upper BVH levels once for all of them (bench_ao: 1.5x single rays per core; the coherent
     * flag loses on cosine rays). Each ray's answer is the same as rtcOccluded1's, so the output
     * bits do not change. */
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    struct RTCRay rays[MB_AO_STREAM]; /* RTC_ALIGN(16) by declaration */
    uint32_t m = 0;
    float tangent[3], bitangent[3], org[3];
    for (uint32_t r = 0; r < count; ++r) {
        const mb_ao_run *run = &runs[r];
        open[r] = 0;
        mb_orthonormal_basis(run->hit->shading_normal, tangent, bitangent);
        mb_offset_ray_origin(run->hit->position, run->hit->geometric_normal, run->hit->extent, org);
        float uv[MB_AO_POINTS][2];
        for (uint32_t i = run->first, got = 0, used = 0; i < run->first + run->count; ++i, ++used) {
            if (used == got) { /* the next points of the run, generated together */
                got = run->first + run->count - i < MB_AO_POINTS ? run->first + run->count - i : MB_AO_POINTS;
                mb_sampler_points(t->sampler, run->texel, i, got, run->total, uv);
                used = 0;
            }
            float dir[3];
            mb_ao_direction(run->hit, tangent, bitangent, uv[used], dir);
            struct RTCRay *ray = &rays[m++];
            ray->org_x = org[0], ray->org_y = org[1], ray->org_z = org[2];
            ray->dir_x = dir[0], ray->dir_y = dir[1], ray->dir_z = dir[2];
            ray->tnear = 0.0f; /* the offset origin already clears the surface */
            ray->tfar = tfar;
            ray->time = 0.0f;
            ray->mask = 0xffffffffu;
            ray->id = r;
            ray->flags = 0;
            if (m == MB_AO_STREAM) {
                occlude_stream(t->scene, &ctx, rays, m, open);
                m = 0;
            }
        }
    }
    if (m)
        occlude_stream(t->scene, &ctx, rays, m, open);
}

uint32_t mb_ao_trace(const mb_ao_tracer *t, const mb_surface_hit *hit, uint64_t texel,
                     uint32_t first, uint32_t count, uint32_t total)
{
    const mb_ao_run run = {hit, texel, first, count, total};
    uint32_t open = 0;
    mb_ao_trace_runs(t, &run, 1, &open);
    return open;
}
