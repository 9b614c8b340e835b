/* pass_ao.c - ambient occlusion (bake/ao.c) at each sample position's hit.
 *
 * Where a texel's rays go comes from the sampler the options resolved (bake/sampler.h): ray i of
 * a texel uses sample point i of the point set keyed by the texel's index, so no value depends
 * on the tile size or the thread.
 *
 * A fixed count (ao_error 0): the texel's `samples` rays are spread over its K x K
 * sub-positions: sub-position j gets mb_rays_of_sub(samples, K*K, j) rays, ray i counted over
 * all its sub-positions, covered or not. The texel's AO is the open fraction over the rays of
 * its sub-positions that hit the high poly; without any, 1 (unoccluded).
 *
 * Adaptive (ao_error > 0): accumulate only keeps the texel's hits, in sub-position order; end
 * traces them in doubling batches until the 95% half-width reaches the target or samples_max
 * (bake/adaptive.h), and records rays and half-width in setup->ao_rays / ao_error. The decision
 * reads only the texel's own rays, so it is as deterministic as the fixed count. */
#include "bake/adaptive.h"
#include "bake/pass.h"

#include <stdlib.h>

typedef struct ao_data {
    mb_adaptive adaptive;        /* target 0: a fixed count */
    uint32_t samples, kk, total; /* rays per texel asked, sub-positions, rays per texel traced */
    uint32_t first[];            /* kk entries: index of sub-position j's first ray */
} ao_data;

typedef struct ao_state {
    uint32_t open, traced;
    uint32_t hit_count;          /* adaptive: hits kept so far */
    mb_surface_hit hits[MB_MAX_SUPERSAMPLE * MB_MAX_SUPERSAMPLE];
} ao_state;

static mb_result ao_prepare(const mb_bake_setup *setup, void **data, mb_error *err)
{
    const mb_bake_stats *st = setup->resolved;
    const uint32_t kk = (uint32_t)(st->supersample * st->supersample);
    ao_data *d = malloc(sizeof *d + kk * sizeof d->first[0]);
    if (!d)
        return mb_error_set(err, MB_ERR_NOMEM, "ao: out of memory");
    d->adaptive = (mb_adaptive){0};
    if (st->ao_error > 0) {
        mb_result r = mb_adaptive_init(&d->adaptive, st->ao_error, st->samples_min, st->samples_max, st->sampler, err);
        if (r != MB_OK) {
            free(d);
            return r;
        }
    }
    d->samples = (uint32_t)st->samples;
    d->kk = kk;
    d->total = 0;
    for (uint32_t j = 0; j < kk; ++j) {
        d->first[j] = d->total;
        d->total += mb_rays_of_sub(d->samples, kk, j);
    }
    *data = d;
    return MB_OK;
}

static void ao_begin(mb_pass_run *run, const mb_pass_texel *texel)
{
    (void)texel;
    ao_state *s = run->state;
    s->open = s->traced = s->hit_count = 0;
}

static void ao_accumulate(mb_pass_run *run, const mb_pass_texel *texel, const mb_pass_sample *sample)
{
    const ao_data *d = run->data;
    ao_state *s = run->state;
    if (d->adaptive.target > 0) {
        s->hits[s->hit_count++] = *sample->hit;
        return;
    }
    uint32_t n = mb_rays_of_sub(d->samples, d->kk, sample->sub);
    s->open += mb_ao_trace(run->setup->tracer, sample->hit, texel->index, d->first[sample->sub], n, d->total);
    s->traced += n;
    run->rays += n;
}

static int ao_end(mb_pass_run *run, const mb_pass_texel *texel)
{
    const ao_data *d = run->data;
    ao_state *s = run->state;
    if (d->adaptive.target > 0) {
        mb_adaptive_texel at;
        mb_adaptive_trace_texel(&d->adaptive, run->setup->tracer, s->hits, s->hit_count, texel->index, &at);
        s->open = at.open;
        s->traced = at.rays;
        run->rays += at.rays;
        run->setup->ao_rays[texel->index] = (float)at.rays;
        run->setup->ao_error[texel->index] = at.half_width;
    }
    mb_pass_put(run->setup, MB_SIG_AO, texel->index,
                s->traced ? (float)((double)s->open / (double)s->traced) : 1.0f);
    return s->traced > 0;
}

/* Every covered sub-position's rays, as if every one hit. Adaptive: samples_max for every
 * texel with a covered sub-position (at most the covered positions, at most every texel). */
static uint64_t ao_rays(const mb_pass_estimate *e)
{
    const mb_bake_stats *st = e->resolved;
    const uint32_t kk = (uint32_t)(st->supersample * st->supersample);
    uint64_t rays = 0, positions = 0;
    for (uint32_t j = 0; j < kk; ++j) {
        rays += e->covered_by_sub[j] * mb_rays_of_sub((uint32_t)st->samples, kk, j);
        positions += e->covered_by_sub[j];
    }
    if (st->ao_error > 0)
        return (positions < st->texels ? positions : st->texels) * (uint64_t)st->samples_max;
    return rays;
}

const mb_pass mb_pass_ao = {
    .name = "ao",
    .reads = MB_INPUT_HIGH | MB_INPUT_PROJECTION,
    .traces_rays = 1,
    .rays_are_ao = 1,
    .writes = MB_SIGNAL_BIT(MB_SIG_AO),
    .state_size = sizeof(ao_state),
    .prepare = ao_prepare,
    .release = free,
    .begin = ao_begin,
    .accumulate = ao_accumulate,
    .end = ao_end,
    .estimate_rays = ao_rays,
};
