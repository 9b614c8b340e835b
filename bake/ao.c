/* ao.c - the AO pass: visibility rays from a high-poly hit. */
#include "bake/ao.h"

#include <math.h>
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define MB_AO_AVX2 1 /* 8 directions at a time where the CPU has AVX2 (checked at run time) */
#endif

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

#if MB_AO_AVX2
/* Eight lanes of mb_cosine_hemisphere then mb_ao_direction: every step as the scalar code does
 * it (target avx2 has no FMA and the file is built without contraction, so the roundings are
 * the same), selects for its branches. The lanes hold points 0 1 4 5 2 3 6 7: the in-lane
 * shuffles that split u from v keep each 128-bit half's points. */
__attribute__((target("avx2"))) static void ao_directions8(const mb_surface_hit *hit, const float t[3],
                                                           const float b[3], const float (*uv)[2], float (*dir)[3])
{
    const __m256 lo = _mm256_loadu_ps(uv[0]), hi = _mm256_loadu_ps(uv[4]);
    const __m256 pu = _mm256_shuffle_ps(lo, hi, _MM_SHUFFLE(2, 0, 2, 0)), pv = _mm256_shuffle_ps(lo, hi, _MM_SHUFFLE(3, 1, 3, 1));
    const __m256 one = _mm256_set1_ps(1.0f), two = _mm256_set1_ps(2.0f), zero = _mm256_setzero_ps();
    const __m256 sign = _mm256_set1_ps(-0.0f);
    const __m256 a = _mm256_sub_ps(_mm256_mul_ps(two, pu), one), bb = _mm256_sub_ps(_mm256_mul_ps(two, pv), one);
    const __m256 a_major = _mm256_cmp_ps(_mm256_andnot_ps(sign, a), _mm256_andnot_ps(sign, bb), _CMP_GT_OS);
    const __m256 r = _mm256_blendv_ps(bb, a, a_major), minor = _mm256_blendv_ps(a, bb, a_major);
    const __m256 tt = _mm256_blendv_ps(zero, _mm256_div_ps(minor, r), _mm256_cmp_ps(r, zero, _CMP_NEQ_UQ));
    const __m256 x = _mm256_mul_ps(tt, _mm256_set1_ps(0.785398163397448309616f)), x2 = _mm256_mul_ps(x, x);
    __m256 sine = _mm256_add_ps(_mm256_set1_ps(-1.0f / 5040), _mm256_mul_ps(x2, _mm256_set1_ps(1.0f / 362880)));
    sine = _mm256_add_ps(_mm256_set1_ps(1.0f / 120), _mm256_mul_ps(x2, sine));
    sine = _mm256_add_ps(_mm256_set1_ps(-1.0f / 6), _mm256_mul_ps(x2, sine));
    sine = _mm256_mul_ps(x, _mm256_add_ps(one, _mm256_mul_ps(x2, sine)));
    __m256 cosine = _mm256_add_ps(_mm256_set1_ps(1.0f / 40320), _mm256_mul_ps(x2, _mm256_set1_ps(-1.0f / 3628800)));
    cosine = _mm256_add_ps(_mm256_set1_ps(-1.0f / 720), _mm256_mul_ps(x2, cosine));
    cosine = _mm256_add_ps(_mm256_set1_ps(1.0f / 24), _mm256_mul_ps(x2, cosine));
    cosine = _mm256_add_ps(_mm256_set1_ps(-0.5f), _mm256_mul_ps(x2, cosine));
    cosine = _mm256_add_ps(one, _mm256_mul_ps(x2, cosine));
    const __m256 lx = _mm256_mul_ps(r, _mm256_blendv_ps(sine, cosine, a_major));
    const __m256 ly = _mm256_mul_ps(r, _mm256_blendv_ps(cosine, sine, a_major));
    const __m256 z2 = _mm256_sub_ps(_mm256_sub_ps(one, _mm256_mul_ps(lx, lx)), _mm256_mul_ps(ly, ly));
    const __m256 lz = _mm256_blendv_ps(zero, _mm256_sqrt_ps(z2), _mm256_cmp_ps(z2, zero, _CMP_GT_OS));
    const float *ns = hit->shading_normal, *ng = hit->geometric_normal;
    __m256 d[3];
    for (int c = 0; c < 3; ++c)
        d[c] = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(lx, _mm256_set1_ps(t[c])), _mm256_mul_ps(ly, _mm256_set1_ps(b[c]))),
                             _mm256_mul_ps(lz, _mm256_set1_ps(ns[c])));
    const __m256 dg = _mm256_add_ps(
        _mm256_add_ps(_mm256_mul_ps(d[0], _mm256_set1_ps(ng[0])), _mm256_mul_ps(d[1], _mm256_set1_ps(ng[1]))),
        _mm256_mul_ps(d[2], _mm256_set1_ps(ng[2])));
    const __m256 below = _mm256_cmp_ps(dg, zero, _CMP_LT_OS), twice = _mm256_mul_ps(two, dg);
    float out[3][8];
    for (int c = 0; c < 3; ++c)
        _mm256_storeu_ps(out[c], _mm256_blendv_ps(d[c], _mm256_sub_ps(d[c], _mm256_mul_ps(twice, _mm256_set1_ps(ng[c]))), below));
    static const int point_of_lane[8] = {0, 1, 4, 5, 2, 3, 6, 7};
    for (int l = 0; l < 8; ++l) {
        float *o = dir[point_of_lane[l]];
        o[0] = out[0][l], o[1] = out[1][l], o[2] = out[2][l];
    }
}
#endif

void mb_ao_directions(const mb_surface_hit *hit, const float t[3], const float b[3], const float (*uv)[2],
                      uint32_t n, float (*dir)[3])
{
    uint32_t k = 0;
#if MB_AO_AVX2
    if (n >= 8 && __builtin_cpu_supports("avx2"))
        for (; k + 8 <= n; k += 8)
            ao_directions8(hit, t, b, uv + k, dir + k);
#endif
    for (; k < n; ++k)
        mb_ao_direction(hit, t, b, uv[k], dir[k]);
}

/* Rays per rtcOccluded1M call: 16 texels of 64 rays, the best stream in bench_ao; sampler
 * points generated at a time. */
enum { MB_AO_STREAM = 1024, MB_AO_POINTS = 64 };

/* Traces rays[0..m) and counts each open one (no occluder) into open[its id], and when bent is
 * given adds its direction to bent[its id]. */
static void occlude_stream(const mb_scene *scene, struct RTCIntersectContext *ctx, struct RTCRay *rays, uint32_t m,
                           uint32_t *open, double (*bent)[3])
{
    rtcOccluded1M(scene->scene, ctx, rays, m, sizeof rays[0]);
    for (uint32_t k = 0; k < m; ++k) {
        const int is_open = rays[k].tfar >= 0.0f; /* -inf on a hit */
        open[rays[k].id] += (uint32_t)is_open;
        if (bent && is_open) {
            double *b = bent[rays[k].id];
            b[0] += rays[k].dir_x, b[1] += rays[k].dir_y, b[2] += rays[k].dir_z;
        }
    }
}

/* Whether run b continues run a: the same hit, texel and sequence, starting where a ends. */
static int run_continues(const mb_ao_run *a, const mb_ao_run *b)
{
    return b->hit == a->hit && b->texel == a->texel && b->total == a->total && b->first == a->first + a->count;
}

void mb_ao_trace_runs(const mb_ao_tracer *t, const mb_ao_run *runs, uint32_t count, uint32_t *open)
{
    mb_ao_trace_runs_bent(t, runs, count, open, NULL);
}

void mb_ao_trace_runs_bent(const mb_ao_tracer *t, const mb_ao_run *runs, uint32_t count, uint32_t *open,
                           double (*bent)[3])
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
    for (uint32_t r = 0; r < count;) {
        /* A segment: run r and the runs that continue it (an adaptive batch's blocks are runs of
         * 2 rays and up), set up once: one frame and origin, points made 64 at a time across
         * the runs. The points and directions are the same bits as run by run. */
        uint32_t e = r + 1;
        while (e < count && run_continues(&runs[e - 1], &runs[e]))
            ++e;
        const mb_ao_run *run = &runs[r];
        const uint32_t end = runs[e - 1].first + runs[e - 1].count;
        for (uint32_t q = r; q < e; ++q) {
            open[q] = 0;
            if (bent)
                bent[q][0] = bent[q][1] = bent[q][2] = 0;
        }
        mb_orthonormal_basis(run->hit->shading_normal, tangent, bitangent);
        mb_offset_ray_origin(run->hit->position, run->hit->geometric_normal, run->hit->extent, org);
        float uv[MB_AO_POINTS][2], dirs[MB_AO_POINTS][3];
        uint32_t q = r, q_end = run->first + run->count;
        for (uint32_t i = run->first, got = 0, used = 0; i < end; ++i, ++used) {
            while (i >= q_end) { /* the ray's run (one of no rays is passed over) */
                ++q;
                q_end = runs[q].first + runs[q].count;
            }
            if (used == got) { /* the segment's next points and their directions, made together */
                got = end - i < MB_AO_POINTS ? end - i : MB_AO_POINTS;
                mb_sampler_points(t->sampler, run->texel, i, got, run->total, uv);
                mb_ao_directions(run->hit, tangent, bitangent, (const float(*)[2])uv, got, dirs);
                used = 0;
            }
            const float *dir = dirs[used];
            struct RTCRay *ray = &rays[m++];
            ray->org_x = org[0], ray->org_y = org[1], ray->org_z = org[2];
            ray->dir_x = dir[0], ray->dir_y = dir[1], ray->dir_z = dir[2];
            ray->tnear = 0.0f; /* the offset origin already clears the surface */
            ray->tfar = tfar;
            ray->time = 0.0f;
            ray->mask = 0xffffffffu;
            ray->id = q;
            ray->flags = 0;
            if (m == MB_AO_STREAM) {
                occlude_stream(t->scene, &ctx, rays, m, open, bent);
                m = 0;
            }
        }
        r = e;
    }
    if (m)
        occlude_stream(t->scene, &ctx, rays, m, open, bent);
}

uint32_t mb_ao_trace(const mb_ao_tracer *t, const mb_surface_hit *hit, uint64_t texel,
                     uint32_t first, uint32_t count, uint32_t total)
{
    const mb_ao_run run = {hit, texel, first, count, total};
    uint32_t open = 0;
    mb_ao_trace_runs(t, &run, 1, &open);
    return open;
}
