/* ao_paths.c - the bake's AO rays through Embree's query paths (contract: ao_paths.h). */
#define _POSIX_C_SOURCE 200809L
#include "ao_paths.h"

#include <omp.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#if defined(__SSE2__) || defined(__x86_64__)
#include <pmmintrin.h>
#include <xmmintrin.h>
#endif

double bench_cpu_seconds(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec + (double)ru.ru_stime.tv_sec +
           1e-6 * (double)ru.ru_stime.tv_usec;
}

void bench_set_ftz_daz(void)
{
#if defined(__SSE2__) || defined(__x86_64__)
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
#endif
}

void bench_hits_free(bench_hits *h)
{
    free(h->items);
    memset(h, 0, sizeof *h);
}

mb_result bench_collect_hits(const mb_scene *scene, const mb_mesh *low, int width, int height, int tile_size,
                             double front, double back, int threads, bench_hits *out, mb_error *err)
{
    memset(out, 0, sizeof *out);
    float *normals = malloc(3 * low->vertex_count * sizeof(float));
    mb_raster_bins bins;
    memset(&bins, 0, sizeof bins);
    mb_result r = MB_OK;
    if (!normals)
        return mb_error_set(err, MB_ERR_NOMEM, "bench: out of memory for low-poly normals");
    if ((r = mb_mesh_welded_normals(low, normals, err)) != MB_OK ||
        (r = mb_raster_bins_build(low, width, height, tile_size, &bins, err)) != MB_OK) {
        free(normals);
        return r;
    }
    const mb_projector pr = {scene, low, normals, NULL, (float)front, (float)back, MB_BACKFACE_FLIP,
                             MB_PROJECTION_NEAREST, NULL, 0};
    const int tiles = bins.tiles_x * bins.tiles_y;
    const size_t tw = (size_t)(bins.tile_size < width ? bins.tile_size : width);
    const size_t th = (size_t)(bins.tile_size < height ? bins.tile_size : height);
    bench_hit **per_tile = calloc((size_t)tiles, sizeof *per_tile);
    size_t *counts = calloc((size_t)tiles, sizeof *counts);
    uint64_t rays = 0;
    int failed = !per_tile || !counts;
#pragma omp parallel num_threads(threads) reduction(+ : rays)
    {
        bench_set_ftz_daz();
        mb_texel_sample *samples = malloc(tw * th * sizeof *samples);
        bench_hit *scratch = malloc(tw * th * sizeof *scratch);
        mb_surface_hit *row_hits = malloc(tw * sizeof *row_hits);
        uint8_t *row_found = malloc(tw);
#pragma omp for schedule(dynamic, 1)
        for (int tile = 0; tile < tiles; ++tile) {
            if (failed || !samples || !scratch || !row_hits || !row_found) {
#pragma omp atomic write
                failed = 1;
                continue;
            }
            int x0, y0, w, h;
            size_t n = 0;
            mb_raster_tile_stats rs;
            mb_raster_tile(low, &bins, tile, 1, samples, &rs);
            mb_raster_tile_rect(&bins, tile, &x0, &y0, &w, &h);
            for (int i = 0; i < w * h; ++i) {
                if (i % w == 0) /* a new row: projected as the bake does, as streams */
                    mb_project_samples(&pr, &samples[i], (size_t)w, row_hits, row_found, &rays, NULL);
                if (!row_found[i % w])
                    continue;
                bench_hit *bh = &scratch[n];
                bh->hit = row_hits[i % w];
                bh->texel = (uint64_t)(y0 + i / w) * (uint64_t)width + (uint64_t)(x0 + i % w);
                mb_orthonormal_basis(bh->hit.shading_normal, bh->t, bh->b);
                mb_offset_ray_origin(bh->hit.position, bh->hit.geometric_normal, bh->hit.extent, bh->org);
                ++n;
            }
            counts[tile] = n;
            if (n && !(per_tile[tile] = malloc(n * sizeof *scratch))) {
#pragma omp atomic write
                failed = 1;
                continue;
            }
            if (n)
                memcpy(per_tile[tile], scratch, n * sizeof *scratch);
        }
        free(samples);
        free(scratch);
        free(row_hits);
        free(row_found);
    }
    size_t total = 0;
    for (int t = 0; !failed && t < tiles; ++t)
        total += counts[t];
    if (!failed && !(out->items = malloc((total ? total : 1) * sizeof *out->items)))
        failed = 1;
    for (int t = 0; per_tile && t < tiles; ++t) {
        if (!failed && counts[t])
            memcpy(out->items + out->count, per_tile[t], counts[t] * sizeof *out->items);
        out->count += failed ? 0 : counts[t];
        free(per_tile[t]);
    }
    free(per_tile);
    free(counts);
    free(normals);
    mb_raster_bins_free(&bins);
    out->projection_rays = rays;
    if (failed) {
        bench_hits_free(out);
        return mb_error_set(err, MB_ERR_NOMEM, "bench: out of memory collecting hits");
    }
    return MB_OK;
}

static const bench_path paths[] = {
    {"rtcOccluded1, one ray at a time", BENCH_PATH_SINGLE, 1, 1, 0, 0},
    {"rtcOccluded4, a texel's rays", BENCH_PATH_PACKET, 4, 1, 0, 0},
    {"rtcOccluded8, a texel's rays", BENCH_PATH_PACKET, 8, 1, 0, 0},
    {"rtcOccluded16, a texel's rays", BENCH_PATH_PACKET, 16, 1, 0, 0},
    {"rtcOccluded1M, 1 texel, incoherent (the bake's path before)", BENCH_PATH_STREAM1M, 1, 1, 0, 0},
    {"rtcOccluded1M, 16 texels, incoherent (the bake's 1,024-ray streams)", BENCH_PATH_STREAM1M, 1, 16, 0, 0},
    {"rtcOccluded1M, 64 texels (a tile row), incoherent", BENCH_PATH_STREAM1M, 1, 64, 0, 0},
    {"rtcOccluded1M, 1 texel, coherent", BENCH_PATH_STREAM1M, 1, 1, 1, 0},
    {"rtcOccluded1M, 16 texels, coherent", BENCH_PATH_STREAM1M, 1, 16, 1, 0},
    {"rtcOccluded1M, 16 texels by octant, coherent", BENCH_PATH_STREAM1M, 1, 16, 1, 1},
    {"rtcOccludedNM, 16-wide, 1 texel, incoherent", BENCH_PATH_STREAMNM, 16, 1, 0, 0},
    {"rtcOccludedNM, 16-wide, 1 texel, coherent", BENCH_PATH_STREAMNM, 16, 1, 1, 0},
};

int bench_bake_path(void)
{
    for (int p = 0; p < (int)(sizeof paths / sizeof paths[0]); ++p)
        if (paths[p].kind == BENCH_PATH_STREAM1M && paths[p].texels == 16 && !paths[p].coherent &&
            !paths[p].octant_sort)
            return p;
    return 0;
}

const bench_path *bench_paths(int *count)
{
    *count = (int)(sizeof paths / sizeof paths[0]);
    return paths;
}

/* The n AO directions of hit h's texel into dir, made together as the bake's AO pass makes
 * them (mb_sampler_points, then mb_ao_directions; uv is scratch of n points), so every path
 * pays what the bake pays for them. */
static inline void texel_directions(const bench_hit *h, const mb_sampler *s, uint32_t n, float (*uv)[2],
                                    float (*dir)[3])
{
    mb_sampler_points(s, h->texel, 0, n, n, uv);
    mb_ao_directions(&h->hit, h->t, h->b, (const float(*)[2])uv, n, dir);
}

static inline void fill_ray(struct RTCRay *ray, const float org[3], const float dir[3], float tfar)
{
    ray->org_x = org[0], ray->org_y = org[1], ray->org_z = org[2];
    ray->dir_x = dir[0], ray->dir_y = dir[1], ray->dir_z = dir[2];
    ray->tnear = 0, ray->tfar = tfar, ray->time = 0;
    ray->mask = 0xffffffffu, ray->id = 0, ray->flags = 0;
}

/* Field f (RTCRayN order: org x y z, tnear, dir x y z, time, tfar, mask, id, flags) of lane l of
 * an N-wide SOA packet; rtcore_ray.h's RTCRayN accessors are C++ only. */
enum { F_ORG = 0, F_TNEAR = 3, F_DIR = 4, F_TIME = 7, F_TFAR = 8, F_MASK = 9, F_ID = 10, F_FLAGS = 11 };
static inline float *lane_float(struct RTCRayN *ray, unsigned N, int f, unsigned l)
{
    return (float *)ray + (size_t)f * N + l;
}

/* Lane l of an N-wide packet. */
static inline void fill_lane(struct RTCRayN *ray, unsigned N, unsigned l, const float org[3], const float dir[3],
                             float tfar)
{
    for (int c = 0; c < 3; ++c) {
        *lane_float(ray, N, F_ORG + c, l) = org[c];
        *lane_float(ray, N, F_DIR + c, l) = dir[c];
    }
    *lane_float(ray, N, F_TNEAR, l) = 0;
    *lane_float(ray, N, F_TFAR, l) = tfar;
    *lane_float(ray, N, F_TIME, l) = 0;
    unsigned *u = (unsigned *)(void *)ray;
    u[(size_t)F_MASK * N + l] = 0xffffffffu;
    u[(size_t)F_ID * N + l] = 0;
    u[(size_t)F_FLAGS * N + l] = 0;
}

static inline void occluded_packet(unsigned N, const int *valid, RTCScene scene, struct RTCIntersectContext *ctx,
                                   struct RTCRayN *ray)
{
    if (N == 4)
        rtcOccluded4(valid, scene, ctx, (struct RTCRay4 *)ray);
    else if (N == 8)
        rtcOccluded8(valid, scene, ctx, (struct RTCRay8 *)ray);
    else
        rtcOccluded16(valid, scene, ctx, (struct RTCRay16 *)ray);
}

/* The open rays of one texel through the packet or packet-stream path. */
static uint64_t trace_texel_packets(const bench_path *p, RTCScene scene, struct RTCIntersectContext *ctx,
                                    const bench_hit *h, const mb_sampler *s, float tfar, uint32_t n,
                                    struct RTCRay16 *packets, float (*uv)[2], float (*dirs)[3])
{
    const unsigned N = (unsigned)p->width, M = (n + N - 1) / N;
    texel_directions(h, s, n, uv, dirs);
    RTC_ALIGN(64) int valid[16];
    uint64_t open = 0;
    for (unsigned m = 0; m < M; ++m) {
        struct RTCRayN *ray = (struct RTCRayN *)&packets[p->kind == BENCH_PATH_STREAMNM ? m : 0];
        for (unsigned l = 0; l < N; ++l) {
            const uint32_t i = m * N + l;
            const float up[3] = {0, 0, 1}, *dir = i < n ? dirs[i] : up;
            fill_lane(ray, N, l, h->org, dir, tfar);
            valid[l] = i < n ? -1 : 0;
            if (i >= n) /* an inactive ray in a stream: tnear > tfar */
                *lane_float(ray, N, F_TNEAR, l) = 1, *lane_float(ray, N, F_TFAR, l) = 0;
        }
        if (p->kind == BENCH_PATH_PACKET) {
            occluded_packet(N, valid, scene, ctx, ray);
            for (unsigned l = 0; l < N && m * N + l < n; ++l)
                open += *lane_float(ray, N, F_TFAR, l) >= 0;
        }
    }
    if (p->kind == BENCH_PATH_STREAMNM) {
        rtcOccludedNM(scene, ctx, (struct RTCRayN *)packets, N, M, sizeof *packets);
        for (uint32_t i = 0; i < n; ++i)
            open += *lane_float((struct RTCRayN *)&packets[i / N], N, F_TFAR, i % N) >= 0;
    }
    return open;
}

/* The open rays of texels [k0, k1) through rtcOccluded1M, in texel order or by octant. */
static uint64_t trace_stream(const bench_path *p, RTCScene scene, struct RTCIntersectContext *ctx,
                             const bench_hit *hits, size_t k0, size_t k1, const mb_sampler *s, float tfar,
                             uint32_t n, struct RTCRay *rays, uint32_t *order, float (*uv)[2], float (*dirs)[3])
{
    const size_t count = (k1 - k0) * n;
    size_t at[9] = {0};
    for (size_t k = k0; k < k1; ++k) {
        texel_directions(&hits[k], s, n, uv, dirs);
        for (uint32_t i = 0; i < n; ++i) {
            const float *dir = dirs[i];
            size_t slot = (k - k0) * n + i;
            if (p->octant_sort) {
                /* a ray's octant; counted here, placed below */
                unsigned oct = (dir[0] < 0) | (dir[1] < 0) << 1 | (dir[2] < 0) << 2;
                order[slot] = oct;
                at[oct + 1]++;
            }
            fill_ray(&rays[slot], hits[k].org, dir, tfar);
        }
    }
    if (p->octant_sort) {
        /* stable counting sort of the rays by octant, through the spare half of the buffer */
        struct RTCRay *sorted = rays + count;
        for (int o = 0; o < 8; ++o)
            at[o + 1] += at[o];
        for (size_t slot = 0; slot < count; ++slot)
            sorted[at[order[slot]]++] = rays[slot];
        rays = sorted;
    }
    rtcOccluded1M(scene, ctx, rays, (unsigned)count, sizeof *rays);
    uint64_t open = 0;
    for (size_t slot = 0; slot < count; ++slot)
        open += rays[slot].tfar >= 0;
    return open;
}

bench_trace_result bench_trace(const bench_path *path, const mb_scene *scene, const bench_hits *hits,
                               const mb_sampler *sampler, float tfar, uint32_t n, int threads, uint32_t *hit_open)
{
    uint64_t rays = 0, open = 0;
    int failed = 0;
    const size_t batch = path->kind == BENCH_PATH_STREAM1M ? (size_t)path->texels : 1;
    const size_t calls = (hits->count + batch - 1) / batch;
    double t0 = mb_seconds_now(), c0 = bench_cpu_seconds();
#pragma omp parallel num_threads(threads) reduction(+ : rays, open)
    {
        bench_set_ftz_daz();
        struct RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        ctx.flags = path->coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
        /* AOS stream: twice the batch's rays (the octant sort's target), packets: n/width + 1 */
        struct RTCRay *stream = NULL;
        uint32_t *order = NULL;
        struct RTCRay16 *packets = NULL;
        float(*uv)[2] = malloc((size_t)n * sizeof *uv);
        float(*dirs)[3] = malloc((size_t)n * sizeof *dirs);
        if (!uv || !dirs) {
#pragma omp atomic write
            failed = 1;
        }
        if (path->kind == BENCH_PATH_STREAM1M) {
            stream = aligned_alloc(64, ((2 * batch * n * sizeof *stream + 63) / 64) * 64);
            order = malloc(batch * n * sizeof *order);
        } else if (path->kind != BENCH_PATH_SINGLE) {
            packets = aligned_alloc(64, (n / 4 + 1) * sizeof *packets);
        }
        if ((path->kind == BENCH_PATH_STREAM1M && (!stream || !order)) ||
            (path->kind != BENCH_PATH_STREAM1M && path->kind != BENCH_PATH_SINGLE && !packets)) {
#pragma omp atomic write
            failed = 1;
        }
#pragma omp for schedule(dynamic, 16)
        for (size_t c = 0; c < calls; ++c) {
            if (failed)
                continue;
            const size_t k0 = c * batch, k1 = k0 + batch < hits->count ? k0 + batch : hits->count;
            const bench_hit *h = &hits->items[k0];
            if (path->kind == BENCH_PATH_SINGLE) {
                uint32_t texel_open = 0;
                texel_directions(h, sampler, n, uv, dirs);
                for (uint32_t i = 0; i < n; ++i) {
                    const float *dir = dirs[i];
                    struct RTCRay ray;
                    fill_ray(&ray, h->org, dir, tfar);
                    rtcOccluded1(scene->scene, &ctx, &ray);
                    texel_open += ray.tfar >= 0;
                }
                open += texel_open;
                if (hit_open)
                    hit_open[k0] = texel_open;
            } else if (path->kind == BENCH_PATH_STREAM1M) {
                open += trace_stream(path, scene->scene, &ctx, hits->items, k0, k1, sampler, tfar, n, stream, order, uv, dirs);
            } else {
                open += trace_texel_packets(path, scene->scene, &ctx, h, sampler, tfar, n, packets, uv, dirs);
            }
            rays += (uint64_t)(k1 - k0) * n;
        }
        free(stream);
        free(order);
        free(packets);
        free(uv);
        free(dirs);
    }
    bench_trace_result r = {mb_seconds_now() - t0, bench_cpu_seconds() - c0, failed ? 0 : rays, open};
    return r;
}
