/* bake.c - mb_bake: resolve the options, plan the passes the channels need, build the scene,
 * bake every tile in parallel (deterministically), then pad.
 *
 * Supersampling: each texel has K x K sub-positions (raster.h); each covered one is projected on
 * its own. The texel's AO rays are spread over the sub-positions: sub-position j gets
 * samples / (K*K) rays plus one of the remainder if j < samples % (K*K), and at least one, so
 * with fewer samples than sub-positions a texel traces K*K rays. Ray i of a texel (counted over
 * all its sub-positions, covered or not) always uses sample index i of the random stream, keyed
 * by the texel's global index y*W + x, so no result depends on the tile size or thread count.
 * A texel's value is the open fraction over the rays of its covered sub-positions that hit the
 * high poly (the mean over those sub-positions weighted by their ray counts). With adaptive
 * sampling (ao_error > 0) that rule does not apply: bake/adaptive.c traces the texel's rays in
 * batches spread over the sub-positions that hit.
 *
 * Texels that are not valid (uncovered, or covered but every projection missed) hold the
 * channel's neutral value (AO 1) until padding fills those within reach of valid ones.
 */
#include "maskbake.h"

#include "bake/adaptive.h"
#include "bake/ao.h"
#include "bake/dilate.h"
#include "bake/project.h"
#include "bake/raster.h"
#include "bake/sampler.h"
#include "bake/scene.h"
#include "bake/throttle.h"

#include <limits.h>
#include <math.h>
#include <omp.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#if defined(__SSE2__) || defined(__x86_64__)
#include <pmmintrin.h>
#include <xmmintrin.h>
#define MB_HAVE_MXCSR 1
#endif

#define MB_MAX_SIZE 65536
#define MB_MAX_TEXELS ((uint64_t)1 << 31)
#define MB_MAX_SAMPLES (1 << 20)
#define MB_MAX_SUPERSAMPLE 16

static int channel_is_ao(const mb_bake_options *o, int ch)
{
    mb_source_kind k = o->sources[ch].kind;
    return k == MB_SOURCE_AO || (k == MB_SOURCE_DEFAULT && ch == MB_CH_AO);
}

void mb_bake_plan_passes(const mb_bake_options *o, mb_bake_plan *plan)
{
    mb_bake_plan p = {0, 0};
    for (int ch = 0; ch < MB_CH_COUNT; ++ch)
        p.ao |= channel_is_ao(o, ch);
    p.high = p.ao;
    *plan = p;
}


/* Fills the resolved options into stats; usage errors for out-of-range values. */
static mb_result resolve_options(const mb_mesh *low, const mb_mesh *high, const mb_bake_options *o,
                                 const mb_bake_plan *plan, mb_bake_stats *st, mb_error *err)
{
    st->width = o->width ? o->width : 2048;
    st->height = o->height ? o->height : 2048;
    if (st->width < 1 || st->height < 1 || st->width > MB_MAX_SIZE || st->height > MB_MAX_SIZE ||
        (uint64_t)st->width * (uint64_t)st->height > MB_MAX_TEXELS)
        return mb_error_set(err, MB_ERR_USAGE, "size %dx%d out of range (1..%d per side, %llu texels)",
                            o->width, o->height, MB_MAX_SIZE, (unsigned long long)MB_MAX_TEXELS);
    st->samples = o->samples ? o->samples : 64;
    if (st->samples < 1 || st->samples > MB_MAX_SAMPLES)
        return mb_error_set(err, MB_ERR_USAGE, "samples %d out of range (1..%d)", o->samples, MB_MAX_SAMPLES);
    st->supersample = o->supersample ? o->supersample : 1;
    if (st->supersample < 1 || st->supersample > MB_MAX_SUPERSAMPLE)
        return mb_error_set(err, MB_ERR_USAGE, "supersample %d out of range (1..%d)", o->supersample,
                            MB_MAX_SUPERSAMPLE);
    st->padding = o->padding ? o->padding : 16;
    if (st->padding < 0 && st->padding != MB_PADDING_NONE && st->padding != MB_PADDING_INFINITE)
        return mb_error_set(err, MB_ERR_USAGE, "padding %d invalid", o->padding);
    st->tile_size = o->tile_size ? o->tile_size : 64;
    if (st->tile_size < 1 || st->tile_size > 4096)
        return mb_error_set(err, MB_ERR_USAGE, "tile size %d out of range (1..4096)", o->tile_size);
    /* Tiles are numbered with an int: 2^31 texels in tiles of one texel would overflow it. */
    if ((uint64_t)((st->width + st->tile_size - 1) / st->tile_size) *
            (uint64_t)((st->height + st->tile_size - 1) / st->tile_size) > INT_MAX)
        return mb_error_set(err, MB_ERR_USAGE, "tile size %d too small for %dx%d (over %d tiles)",
                            st->tile_size, st->width, st->height, INT_MAX);
    st->threads = o->threads > 0 ? o->threads : omp_get_num_procs();
    if (o->threads < 0)
        return mb_error_set(err, MB_ERR_USAGE, "threads %d invalid", o->threads);
    st->seed = o->seed;
    if ((unsigned)o->sampler >= MB_SAMPLER_COUNT)
        return mb_error_set(err, MB_ERR_USAGE, "sampler %d unknown", (int)o->sampler);
    st->sampler = mb_sampler_resolve(o->sampler);
    if (o->ao_error != 0) {
        mb_adaptive a;
        mb_result r = mb_adaptive_init(&a, o->ao_error, o->samples_min, o->samples_max, st->sampler, err);
        if (r != MB_OK)
            return r;
        st->ao_error = a.target;
        st->samples_min = (int)a.samples_min;
        st->samples_max = (int)a.samples_max;
    }
    for (int ch = 0; ch < MB_CH_COUNT; ++ch) {
        const mb_source *s = &o->sources[ch];
        if (s->kind != MB_SOURCE_DEFAULT && s->kind != MB_SOURCE_CONSTANT && s->kind != MB_SOURCE_AO)
            return mb_error_set(err, MB_ERR_USAGE, "channel %d: unknown source kind %d", ch, (int)s->kind);
        if (s->kind == MB_SOURCE_CONSTANT && !(s->value >= 0.0f && s->value <= 1.0f))
            return mb_error_set(err, MB_ERR_USAGE, "%s: constant %g outside [0, 1]",
                                mb_channel_name((mb_channel)ch), (double)s->value);
    }
    if (!(o->ao_distance >= 0) || !(o->ray_front >= 0) || !(o->ray_back >= 0))
        return mb_error_set(err, MB_ERR_USAGE, "ao distance and ray distances must be >= 0");
    double lo[3], hi[3];
    double low_diag = mb_mesh_bounds(low, lo, hi);
    double high_diag = plan->high ? mb_mesh_bounds(high, lo, hi) : 0;
    st->ao_distance = o->ao_distance > 0 ? o->ao_distance : 0.1 * high_diag;
    st->ray_front = o->ray_front > 0 ? o->ray_front : 0.05 * low_diag;
    st->ray_back = o->ray_back > 0 ? o->ray_back : 0.05 * low_diag;
    st->texels = (uint64_t)st->width * (uint64_t)st->height;
    return MB_OK;
}

/* Everything a tile worker reads; shared, read-only during the parallel loop. */
typedef struct bake_job {
    const mb_mesh *low;
    const mb_raster_bins *bins;
    const mb_projector *projector;
    const mb_ao_tracer *tracer;
    const mb_adaptive *adaptive; /* NULL: a fixed ray count */
    mb_bake_plan plan;
    int width, supersample;
    uint32_t samples;
    float *ao;          /* width * height, or NULL */
    uint8_t *coverage, *miss;
    float *ao_rays, *ao_error; /* with adaptive */
} bake_job;

typedef struct tile_counts {
    uint64_t covered, miss, overlap, rays_projection, rays_ao;
} tile_counts;

/* AO rays of sub-position j of n: an even share, the remainder to the first ones, at least 1. */
static inline uint32_t rays_of_sub(uint32_t samples, uint32_t n, uint32_t j)
{
    uint32_t r = samples / n + (j < samples % n);
    return r ? r : 1;
}

static void bake_tile(const bake_job *job, int tile, mb_texel_sample *samples, tile_counts *c)
{
    mb_surface_hit hit[MB_MAX_SUPERSAMPLE * MB_MAX_SUPERSAMPLE];
    mb_raster_tile_stats rs;
    int x0, y0, w, h;
    mb_raster_tile(job->low, job->bins, tile, job->supersample, samples, &rs);
    mb_raster_tile_rect(job->bins, tile, &x0, &y0, &w, &h);
    c->overlap += rs.overlap_texels;
    const uint32_t kk = (uint32_t)(job->supersample * job->supersample);
    uint32_t total = 0;
    for (uint32_t j = 0; j < kk; ++j)
        total += rays_of_sub(job->samples, kk, j);
    for (int ty = 0; ty < h; ++ty)
        for (int tx = 0; tx < w; ++tx) {
            const size_t texel = (size_t)(y0 + ty) * (size_t)job->width + (size_t)(x0 + tx);
            const mb_texel_sample *sub = samples + ((size_t)ty * (size_t)w + (size_t)tx) * kk;
            int covered = 0, hits = 0;
            uint32_t first = 0, open = 0, traced = 0;
            for (uint32_t j = 0; j < kk; first += rays_of_sub(job->samples, kk, j), ++j) {
                if (sub[j].triangle == MB_NO_TRIANGLE)
                    continue;
                covered = 1;
                if (!job->plan.high)
                    continue;
                if (!mb_project_sample(job->projector, &sub[j], &hit[hits], &c->rays_projection))
                    continue;
                if (job->plan.ao && !job->adaptive) {
                    uint32_t n = rays_of_sub(job->samples, kk, j);
                    open += mb_ao_trace(job->tracer, &hit[hits], texel, first, n, total);
                    traced += n;
                }
                ++hits;
            }
            if (job->plan.ao && job->adaptive) {
                mb_adaptive_texel at;
                mb_adaptive_trace_texel(job->adaptive, job->tracer, hit, (uint32_t)hits, texel, &at);
                open = at.open;
                traced = at.rays;
                job->ao_rays[texel] = (float)at.rays;
                job->ao_error[texel] = at.half_width;
            }
            int missed = covered && job->plan.high && !hits;
            job->coverage[texel] = (uint8_t)covered;
            job->miss[texel] = (uint8_t)missed;
            c->covered += (uint64_t)covered;
            c->miss += (uint64_t)missed;
            c->rays_ao += traced;
            if (job->ao)
                job->ao[texel] = traced ? (float)((double)open / (double)traced) : 1.0f;
        }
}

/* Runs every tile; tiles are independent, each writes only its own texels. */
static mb_result bake_tiles(const bake_job *job, int threads, mb_progress_fn progress, void *user,
                            tile_counts *sum, mb_error *err)
{
    const int tile_count = job->bins->tiles_x * job->bins->tiles_y;
    /* The largest tile, not tile_size squared: a tile never extends past the image. */
    const int ts = job->bins->tile_size;
    const size_t tw = (size_t)(ts < job->bins->width ? ts : job->bins->width);
    const size_t th = (size_t)(ts < job->bins->height ? ts : job->bins->height);
    const size_t scratch = tw * th * (size_t)job->supersample * (size_t)job->supersample;
    mb_throttle thr;
    mb_throttle_start(&thr, progress, user, "bake");
    mb_throttle_report(&thr, 0, 1);
    atomic_int done, failed;
    atomic_init(&done, 0);
    atomic_init(&failed, 0);
    uint64_t covered = 0, miss = 0, overlap = 0, rays_p = 0, rays_a = 0;

#pragma omp parallel num_threads(threads) reduction(+ : covered, miss, overlap, rays_p, rays_a)
    {
#ifdef MB_HAVE_MXCSR
        /* Denormals make traversal slow; restore the caller's mode afterwards. */
        unsigned int csr = _mm_getcsr();
        _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
        _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
#endif
        mb_texel_sample *samples = malloc(scratch * sizeof *samples); /* once per thread */
        if (!samples)
            atomic_store(&failed, 1);
#pragma omp for schedule(dynamic, 1)
        for (int tile = 0; tile < tile_count; ++tile) {
            if (atomic_load(&failed))
                continue;
            tile_counts c = {0, 0, 0, 0, 0};
            bake_tile(job, tile, samples, &c);
            covered += c.covered;
            miss += c.miss;
            overlap += c.overlap;
            rays_p += c.rays_projection;
            rays_a += c.rays_ao;
            int d = atomic_fetch_add(&done, 1) + 1;
            mb_throttle_report(&thr, (double)d / tile_count, 0);
        }
        free(samples);
#ifdef MB_HAVE_MXCSR
        _mm_setcsr(csr);
#endif
    }
    if (atomic_load(&failed))
        return mb_error_set(err, MB_ERR_NOMEM, "bake: out of memory for tile scratch (%zu samples)", scratch);
    mb_throttle_report(&thr, 1, 1);
    sum->covered = covered, sum->miss = miss, sum->overlap = overlap;
    sum->rays_projection = rays_p, sum->rays_ao = rays_a;
    return MB_OK;
}

static mb_result check_cage(const mb_mesh *low, const mb_mesh *cage, mb_error *err)
{
    if (cage->triangle_count != low->triangle_count || cage->vertex_count != low->vertex_count)
        return mb_error_set(err, MB_ERR_INPUT,
                            "cage: %zu triangles and %zu vertices, but the low poly has %zu and %zu "
                            "(a cage needs the low poly's topology)",
                            cage->triangle_count, cage->vertex_count, low->triangle_count,
                            low->vertex_count);
    return mb_mesh_validate(cage, "cage", 0, err);
}

mb_result mb_bake(const mb_mesh *low, const mb_mesh *high, const mb_bake_options *opts,
                  mb_bake_result *out, mb_error *err)
{
    mb_bake_options defaults;
    memset(&defaults, 0, sizeof defaults);
    if (!opts)
        opts = &defaults;
    if (!out)
        return mb_error_set(err, MB_ERR_USAGE, "bake: no result struct");
    memset(out, 0, sizeof *out);
    if (!low)
        return mb_error_set(err, MB_ERR_USAGE, "bake: no low poly");
    mb_result r = mb_mesh_validate(low, "low poly", 1, err);
    if (r != MB_OK)
        return r;
    mb_bake_plan plan;
    mb_bake_plan_passes(opts, &plan);
    if (plan.high) {
        if (!high)
            return mb_error_set(err, MB_ERR_USAGE, "bake: the requested channels need a high poly");
        if ((r = mb_mesh_validate(high, "high poly", 0, err)) != MB_OK)
            return r;
    }
    if (opts->cage && plan.high && (r = check_cage(low, opts->cage, err)) != MB_OK)
        return r;
    mb_bake_stats *st = &out->stats;
    if ((r = resolve_options(low, high, opts, &plan, st, err)) != MB_OK)
        return r;

    const int W = st->width, H = st->height;
    const size_t texels = (size_t)st->texels;
    out->width = W;
    out->height = H;
    mb_scene scene;
    memset(&scene, 0, sizeof scene);
    mb_raster_bins bins;
    memset(&bins, 0, sizeof bins);
    float *low_normals = NULL;
    uint8_t *valid = NULL;

    out->coverage = calloc(texels, 1);
    out->miss = calloc(texels, 1);
    float *ao = plan.ao ? malloc(texels * sizeof(float)) : NULL;
    int ao_owned = 0; /* once out->channels holds ao, mb_bake_result_free releases it */
    if (plan.ao && st->ao_error > 0) {
        out->ao_rays = calloc(texels, sizeof(float));
        out->ao_error = calloc(texels, sizeof(float));
    }
    if (!out->coverage || !out->miss || (plan.ao && !ao) ||
        (plan.ao && st->ao_error > 0 && (!out->ao_rays || !out->ao_error))) {
        r = mb_error_set(err, MB_ERR_NOMEM, "bake: out of memory for %dx%d output planes", W, H);
        goto fail;
    }
    if (plan.high) {
        double t0 = mb_seconds_now();
        mb_scene_options so = {st->threads, NULL, opts->floor, 0, opts->progress, opts->progress_user};
        if ((r = mb_scene_create(&scene, high, &so, err)) != MB_OK ||
            (r = mb_scene_build(&scene, err)) != MB_OK) {
            goto fail;
        }
        st->seconds_scene_build = mb_seconds_now() - t0;
        low_normals = malloc(3 * low->vertex_count * sizeof(float));
        if (!low_normals) {
            r = mb_error_set(err, MB_ERR_NOMEM, "bake: out of memory for low-poly normals");
            goto fail;
        }
        if ((r = mb_mesh_welded_normals(low, low_normals, err)) != MB_OK) {
            goto fail;
        }
    }

    double t_bake = mb_seconds_now();
    if ((r = mb_raster_bins_build(low, W, H, st->tile_size, &bins, err)) != MB_OK) {
        goto fail;
    }
    mb_sampler sampler;
    mb_sampler_init(&sampler, st->sampler, st->seed);
    mb_projector projector = {&scene, low, low_normals, opts->cage, (float)st->ray_front,
                              (float)st->ray_back};
    mb_ao_tracer tracer = {&scene, &sampler, (float)st->ao_distance};
    mb_adaptive adaptive = {st->ao_error, (uint32_t)st->samples_min, (uint32_t)st->samples_max};
    bake_job job = {low, &bins, &projector, &tracer, st->ao_error > 0 ? &adaptive : NULL, plan, W,
                    st->supersample, (uint32_t)st->samples, ao, out->coverage, out->miss,
                    out->ao_rays, out->ao_error};
    tile_counts counts = {0, 0, 0, 0, 0};
    r = bake_tiles(&job, st->threads, opts->progress, opts->progress_user, &counts, err);
    if (r == MB_OK && scene.device_error[0])
        r = mb_error_set(err, MB_ERR_FAILED, "embree: tracing failed: %s", scene.device_error);
    st->seconds_bake = mb_seconds_now() - t_bake;
    mb_raster_bins_free(&bins);
    mb_scene_free(&scene);
    free(low_normals);
    low_normals = NULL;
    if (r != MB_OK)
        goto fail;
    st->covered_texels = counts.covered;
    st->miss_texels = counts.miss;
    st->overlap_texels = counts.overlap;
    st->rays_projection = counts.rays_projection;
    st->rays_ao = counts.rays_ao;

    /* Padding over every baked plane; valid = covered and found on the high poly. */
    if (ao && st->padding != MB_PADDING_NONE) {
        double t0 = mb_seconds_now();
        mb_throttle thr;
        mb_throttle_start(&thr, opts->progress, opts->progress_user, "padding");
        mb_throttle_report(&thr, 0, 1);
        valid = malloc(texels);
        if (!valid) {
            r = mb_error_set(err, MB_ERR_NOMEM, "bake: out of memory for the padding mask");
            goto fail;
        }
        int any_valid = 0;
        for (size_t i = 0; i < texels; ++i)
            any_valid |= valid[i] = out->coverage[i] && !out->miss[i];
        float *planes[1] = {ao};
        /* Without a valid texel none is within reach of one: all keep the neutral value, also for
         * infinite padding (push-pull would fill an image without valid texels with 0). */
        r = any_valid ? mb_dilate(planes, 1, valid, W, H, st->padding, err) : MB_OK;
        free(valid);
        valid = NULL;
        if (r != MB_OK) {
            goto fail;
        }
        mb_throttle_report(&thr, 1, 1);
        st->seconds_padding = mb_seconds_now() - t0;
    }

    /* Each channel whose source is AO owns a plane: the first takes the bake, the rest copies. */
    for (int ch = 0; ao && ch < MB_CH_COUNT; ++ch) {
        if (!channel_is_ao(opts, ch))
            continue;
        if (!ao_owned) {
            out->channels[ch] = ao;
            ao_owned = 1;
            continue;
        }
        if (!(out->channels[ch] = malloc(texels * sizeof(float)))) {
            r = mb_error_set(err, MB_ERR_NOMEM, "bake: out of memory for channel planes");
            goto fail;
        }
        memcpy(out->channels[ch], ao, texels * sizeof(float));
    }
    return MB_OK;

fail:
    if (!ao_owned)
        free(ao);
    mb_raster_bins_free(&bins);
    mb_scene_free(&scene);
    free(low_normals);
    free(valid);
    mb_bake_result_free(out);
    return r;
}

void mb_bake_channel_set(const mb_bake_result *result, const mb_bake_options *opts, mb_channel_set *set)
{
    mb_channel_set_init(set, result ? result->width : 0, result ? result->height : 0);
    for (int ch = 0; ch < MB_CH_COUNT; ++ch) {
        if (result && result->channels[ch])
            set->planes[ch] = result->channels[ch];
        else if (opts && opts->sources[ch].kind == MB_SOURCE_CONSTANT)
            set->constants[ch] = opts->sources[ch].value;
    }
}

void mb_bake_result_free(mb_bake_result *result)
{
    if (!result)
        return;
    for (int ch = 0; ch < MB_CH_COUNT; ++ch)
        free(result->channels[ch]);
    free(result->coverage);
    free(result->miss);
    free(result->ao_rays);
    free(result->ao_error);
    memset(result, 0, sizeof *result);
}
