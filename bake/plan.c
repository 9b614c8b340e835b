/* plan.c - the pass table and the plan: from the requested signals back through the table to
 * the passes that must run, and what they are expected to cost. */
#include "bake/plan.h"

#include "bake/adaptive.h"
#include "bake/budget.h"
#include "bake/denoise.h"
#include "bake/footprint.h"
#include "bake/pass.h"
#include "bake/raster.h"

#include <limits.h>
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MB_MAX_SIZE MB_BAKE_MAX_SIDE
#define MB_MAX_TEXELS MB_BAKE_MAX_TEXELS
#define MB_MAX_SAMPLES (1 << 20)

#define MB_PASS_ENTRY(name) &mb_pass_##name,
static const mb_pass *const pass_table[] = {MB_PASS_TABLE(MB_PASS_ENTRY)};
#undef MB_PASS_ENTRY
#define MB_PASS_COUNT ((int)(sizeof pass_table / sizeof pass_table[0]))
_Static_assert(sizeof pass_table / sizeof pass_table[0] <= MB_MAX_PASSES, "raise MB_MAX_PASSES");

const mb_pass *const *mb_pass_table(int *count)
{
    *count = MB_PASS_COUNT;
    return pass_table;
}

uint32_t mb_pass_select(const mb_bake_stats *resolved, int flags[MB_MAX_PASSES])
{
    const mb_signal_set signals = resolved->signals;
    uint32_t reads = 0;
    memset(flags, 0, MB_MAX_PASSES * sizeof flags[0]);
    /* The writers of the requested signals, then (backwards, since providers come first in the
     * table) every provider of an input a selected pass reads. */
    for (int i = 0; i < MB_PASS_COUNT; ++i)
        if (pass_table[i]->writes & signals) {
            flags[i] = 1;
            reads |= mb_pass_inputs(pass_table[i], resolved);
        }
    for (int i = MB_PASS_COUNT - 1; i >= 0; --i)
        if (!flags[i] && (pass_table[i]->provides & reads)) {
            flags[i] = 1;
            reads |= mb_pass_inputs(pass_table[i], resolved);
        }
    return reads;
}

int mb_bake_reads_high_textures(const mb_bake_options *o)
{
    mb_bake_stats st;
    mb_error ignored;
    int flags[MB_MAX_PASSES];
    memset(&st, 0, sizeof st);
    /* Invalid options read nothing here: the bake refuses them with its own message. */
    if (!o->signals_given || mb_bake_resolve_options(o, &st, &ignored) != MB_OK)
        return 0;
    mb_pass_select(&st, flags);
    for (int i = 0; i < MB_PASS_COUNT; ++i)
        if (flags[i] && (pass_table[i]->reads_textures || pass_table[i]->shading_normal))
            return 1;
    return 0;
}

mb_result mb_pass_requested_signals(const mb_bake_options *o, mb_signal_set *signals, mb_error *err)
{
    if (!o->signals_given) {
        *signals = MB_SIGNAL_BIT(MB_SIG_AO);
        return MB_OK;
    }
    if (o->signals & ~MB_SIGNAL_ALL)
        return mb_error_set(err, MB_ERR_USAGE, "signals: unknown signal bits 0x%llx",
                            (unsigned long long)(o->signals & ~MB_SIGNAL_ALL));
    *signals = o->signals;
    return MB_OK;
}

mb_result mb_bake_resolve_options(const mb_bake_options *o, mb_bake_stats *st, mb_error *err)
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
    st->footprint_samples = o->footprint_samples ? o->footprint_samples : MB_FOOTPRINT_SAMPLES_DEFAULT;
    st->footprint_everywhere = o->footprint_samples > 0;
    if (st->footprint_samples < 1 || st->footprint_samples > MB_FOOTPRINT_SAMPLES_MAX)
        return mb_error_set(err, MB_ERR_USAGE, "footprint samples %d out of range (1..%d)", o->footprint_samples,
                            MB_FOOTPRINT_SAMPLES_MAX);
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
    if (o->shard_count < 0 || (o->shard_count == 0 && o->shard_index != 0) ||
        (o->shard_count > 0 && (o->shard_index < 1 || o->shard_index > o->shard_count)))
        return mb_error_set(err, MB_ERR_USAGE, "shard %d/%d invalid (K in 1..N)", o->shard_index, o->shard_count);
    st->shard_index = o->shard_index;
    st->shard_count = o->shard_count;
    if (o->threads < 0)
        return mb_error_set(err, MB_ERR_USAGE, "threads %d invalid", o->threads);
    st->threads = o->threads > 0 ? o->threads : omp_get_num_procs();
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
    if (o->backface != MB_BACKFACE_AUTO && o->backface != MB_BACKFACE_FLIP && o->backface != MB_BACKFACE_IGNORE &&
        o->backface != MB_BACKFACE_KEEP)
        return mb_error_set(err, MB_ERR_USAGE, "unknown back-face rule %d", (int)o->backface);
    if (o->uv_wrap != MB_UV_WRAP_REPEAT && o->uv_wrap != MB_UV_WRAP_CLIP)
        return mb_error_set(err, MB_ERR_USAGE, "unknown UV wrap rule %d", (int)o->uv_wrap);
    st->backface = o->backface;
    if (o->projection != MB_PROJECTION_NEAREST && o->projection != MB_PROJECTION_CAGE_FIRST)
        return mb_error_set(err, MB_ERR_USAGE, "unknown projection rule %d", (int)o->projection);
    st->projection = o->projection;
    if (o->bvh != MB_BVH_MEDIUM && o->bvh != MB_BVH_LOW && o->bvh != MB_BVH_HIGH)
        return mb_error_set(err, MB_ERR_USAGE, "unknown BVH build %d", (int)o->bvh);
    st->bvh = o->bvh;
    st->uv_wrap = o->uv_wrap;
    st->denoise = o->denoise;
    if (o->denoise != MB_DENOISE_OFF && o->denoise != MB_DENOISE_ON)
        return mb_error_set(err, MB_ERR_USAGE, "unknown denoise mode %d", (int)o->denoise);
    if (o->denoise == MB_DENOISE_ON && o->shard_count)
        return mb_error_set(err, MB_ERR_USAGE, "denoise: a sharded bake cannot be denoised (the filter reads "
                            "neighbouring tiles of other shards); bake unsharded or without it");
    if (!(o->ao_distance >= 0) || !(o->ray_front >= 0) || !(o->ray_back >= 0))
        return mb_error_set(err, MB_ERR_USAGE, "ao distance and ray distances must be >= 0");
    if (!(o->thickness_distance >= 0) || isinf(o->thickness_distance))
        return mb_error_set(err, MB_ERR_USAGE, "thickness distance %g: must be finite and >= 0", o->thickness_distance);
    if ((unsigned)o->id_source >= MB_ID_COUNT)
        return mb_error_set(err, MB_ERR_USAGE, "unknown id source %d", (int)o->id_source);
    if (o->has_base_smoothness && !(o->base_smoothness >= 0.0f && o->base_smoothness <= 1.0f))
        return mb_error_set(err, MB_ERR_USAGE, "base smoothness %g outside [0, 1]", (double)o->base_smoothness);
    if (o->normal_convention != MB_NORMAL_OPENGL && o->normal_convention != MB_NORMAL_DIRECTX)
        return mb_error_set(err, MB_ERR_USAGE, "normal convention %d unknown", (int)o->normal_convention);
    st->texels = (uint64_t)st->width * (uint64_t)st->height;
    mb_result r = mb_pass_requested_signals(o, &st->signals, err);
    if (r != MB_OK)
        return r;
    /* Before anything is allocated: a map that cannot fit is refused with what it would need. */
    mb_memory_estimate need;
    mb_bake_estimate_memory(st, NULL, &need);
    char what[64];
    snprintf(what, sizeof what, "bake: a %dx%d map", st->width, st->height);
    return mb_memory_check(what, need.total, err);
}

void mb_bake_plan_of(const mb_bake_stats *st, mb_bake_plan *plan)
{
    memset(plan, 0, sizeof *plan);
    plan->signals = st->signals;
    int flags[MB_MAX_PASSES];
    uint32_t reads = mb_pass_select(st, flags);
    /* Which requested signals each input serves, for the providers' needed_by. */
    mb_signal_set served[MB_INPUT_COUNT] = {0};
    for (int i = 0; i < MB_PASS_COUNT; ++i)
        for (int b = 0; b < MB_INPUT_COUNT; ++b)
            if (flags[i] && (mb_pass_inputs(pass_table[i], st) & (1u << b)))
                served[b] |= pass_table[i]->writes & st->signals;
    for (int i = 0; i < MB_PASS_COUNT; ++i) {
        if (!flags[i])
            continue;
        const mb_pass *p = pass_table[i];
        mb_plan_pass *out = &plan->passes[plan->pass_count++];
        out->name = p->name;
        out->signals = p->writes & st->signals;
        out->needed_by = out->signals;
        for (int b = 0; b < MB_INPUT_COUNT; ++b)
            if (p->provides & (1u << b))
                out->needed_by |= served[b];
        out->reads_high = ((mb_pass_inputs(p, st) | p->provides) & MB_INPUT_HIGH) != 0;
        out->traces_rays = p->traces_rays;
    }
    /* The denoiser, after the passes whose ray-estimated signals it filters. */
    mb_signal_set denoised = mb_denoised_signals(st, flags);
    if (denoised) {
        mb_plan_pass *out = &plan->passes[plan->pass_count++];
        out->name = MB_DENOISE_PASS_NAME;
        out->signals = out->needed_by = denoised;
    }
    plan->needs_high = (reads & MB_INPUT_HIGH) != 0;
    plan->needs_scene = plan->needs_high;
}

mb_signal_set mb_denoised_signals(const mb_bake_stats *st, const int flags[MB_MAX_PASSES])
{
    mb_signal_set by_ao = 0, by_own = 0;
    for (int i = 0; st->denoise == MB_DENOISE_ON && i < MB_PASS_COUNT; ++i)
        if (flags[i] && (mb_pass_inputs(pass_table[i], st) & MB_INPUT_PROJECTION)) {
            if (pass_table[i]->denoise_weights == MB_DENOISE_BY_OWN)
                by_own |= pass_table[i]->denoised & st->signals;
            else
                by_ao |= pass_table[i]->denoised & st->signals;
        }
    return (by_ao & MB_SIGNAL_BIT(MB_SIG_AO) ? by_ao : 0) | by_own;
}

/* Counts covered sample positions of low over every tile: at K sub-positions per axis per
 * sub-position index (covered_by_sub, K*K entries) when footprint is NULL, else the footprint's
 * positions (covered_by_sub[0] their total). */
static mb_result count_coverage(const mb_mesh *low, const mb_bake_stats *st, int k, const mb_footprint *footprint,
                                uint64_t *covered_by_sub, mb_error *err)
{
    mb_raster_bins bins;
    mb_result r = mb_raster_bins_build_wrap(low, st->width, st->height, st->tile_size, st->uv_wrap, &bins, err);
    if (r != MB_OK)
        return r;
    const int kk = footprint ? (int)footprint->count : k * k, tiles = bins.tiles_x * bins.tiles_y;
    const int bins_kept = footprint ? 1 : kk;
    const size_t tw = (size_t)(bins.tile_size < bins.width ? bins.tile_size : bins.width);
    const size_t th = (size_t)(bins.tile_size < bins.height ? bins.tile_size : bins.height);
    int failed = 0;
    memset(covered_by_sub, 0, (size_t)bins_kept * sizeof *covered_by_sub);
#pragma omp parallel num_threads(st->threads)
    {
        mb_texel_sample *samples = malloc(tw * th * (size_t)kk * sizeof *samples);
        double(*offsets)[2] = footprint ? malloc(tw * th * (size_t)kk * sizeof *offsets) : NULL;
        uint64_t *mine = calloc((size_t)bins_kept, sizeof *mine);
        const int ok = samples && mine && (!footprint || offsets);
        if (!ok) {
#pragma omp atomic write
            failed = 1;
        }
#pragma omp for schedule(dynamic, 1)
        for (int t = 0; t < tiles; ++t) {
            if (!ok)
                continue;
            int x0, y0, w, h;
            mb_raster_tile_stats rs;
            if (footprint)
                mb_footprint_tile(footprint, low, &bins, t, offsets, samples, &rs);
            else
                mb_raster_tile(low, &bins, t, k, samples, &rs);
            mb_raster_tile_rect(&bins, t, &x0, &y0, &w, &h);
            for (size_t i = 0; i < (size_t)w * (size_t)h * (size_t)kk; ++i)
                mine[i % (size_t)bins_kept] += samples[i].triangle != MB_NO_TRIANGLE;
        }
#pragma omp critical
        for (int j = 0; mine && j < bins_kept; ++j)
            covered_by_sub[j] += mine[j];
        free(samples);
        free(offsets);
        free(mine);
    }
    mb_raster_bins_free(&bins);
    if (failed)
        return mb_error_set(err, MB_ERR_NOMEM, "plan: out of memory rasterizing the coverage");
    return MB_OK;
}

uint64_t mb_pass_estimate_covered(const mb_pass_estimate *e, int k)
{
    uint64_t by_sub[16 * 16], covered = 0;
    const uint64_t all = e->resolved->texels * (uint64_t)k * (uint64_t)k;
    if (!e->low || k < 1 || k > 16 || count_coverage(e->low, e->resolved, k, NULL, by_sub, NULL) != MB_OK)
        return all; /* the bound without a low poly */
    for (int j = 0; j < k * k; ++j)
        covered += by_sub[j];
    return covered;
}

uint64_t mb_pass_estimate_footprint(const mb_pass_estimate *e)
{
    mb_footprint f;
    mb_footprint_init(&f, e->resolved->seed, (uint32_t)e->resolved->footprint_samples, 0);
    uint64_t covered;
    if (!e->low || count_coverage(e->low, e->resolved, 0, &f, &covered, NULL) != MB_OK)
        return e->resolved->texels * f.count; /* the bound without a low poly */
    return covered;
}

mb_result mb_bake_plan_passes(const mb_mesh *low, const mb_bake_options *opts, mb_bake_plan *plan,
                              mb_error *err)
{
    mb_bake_options defaults;
    memset(&defaults, 0, sizeof defaults);
    if (!opts)
        opts = &defaults;
    if (!plan)
        return mb_error_set(err, MB_ERR_USAGE, "plan: no plan struct");
    memset(plan, 0, sizeof *plan);
    mb_bake_stats st;
    memset(&st, 0, sizeof st);
    mb_result r = mb_bake_resolve_options(opts, &st, err);
    if (r != MB_OK)
        return r;
    if (low && (r = mb_mesh_validate(low, "low poly", 1, err)) != MB_OK)
        return r;
    mb_bake_plan_of(&st, plan);
    plan->width = st.width;
    plan->height = st.height;
    plan->samples = st.samples;
    plan->supersample = st.supersample;
    plan->footprint_samples = st.footprint_samples;
    if (plan->pass_count == 0)
        return MB_OK;

    const int kk = st.supersample * st.supersample;
    uint64_t covered_by_sub[16 * 16];
    if (low && (r = count_coverage(low, &st, st.supersample, NULL, covered_by_sub, err)) != MB_OK)
        return r;
    for (int j = 0; !low && j < kk; ++j)
        covered_by_sub[j] = st.texels;
    mb_pass_estimate e = {&st, opts, covered_by_sub, low};
    int count;
    const mb_pass *const *table = mb_pass_table(&count);
    for (int i = 0; i < plan->pass_count; ++i)
        for (int t = 0; t < count; ++t)
            if (table[t]->name == plan->passes[i].name && table[t]->estimate_rays) {
                plan->passes[i].estimated_rays = table[t]->estimate_rays(&e);
                plan->estimated_rays += plan->passes[i].estimated_rays;
                plan->passes[i].traces_rays = plan->passes[i].estimated_rays > 0;
            }
    return MB_OK;
}
