/* pass_ao.c - ambient occlusion (bake/ao.c) at each sample position's hit.
 *
 * The texel's `samples` rays are spread over its K x K sub-positions: sub-position j gets
 * mb_rays_of_sub(samples, K*K, j) rays. Ray i of a texel (counted over all its sub-positions,
 * covered or not) uses sample index i of the random stream keyed by the texel's index, so no
 * value depends on the tile size or the thread. The texel's AO is the open fraction over the
 * rays of its sub-positions that hit the high poly; without any, 1 (unoccluded). */
#include "bake/pass.h"

#include <stdlib.h>

typedef struct ao_data {
    uint32_t samples, kk, total; /* rays per texel asked, sub-positions, rays per texel traced */
    uint32_t first[];            /* kk entries: index of sub-position j's first ray */
} ao_data;

typedef struct ao_state {
    uint32_t open, traced;
} ao_state;

static mb_result ao_prepare(const mb_bake_setup *setup, void **data, mb_error *err)
{
    const uint32_t kk = (uint32_t)(setup->resolved->supersample * setup->resolved->supersample);
    ao_data *d = malloc(sizeof *d + kk * sizeof d->first[0]);
    if (!d)
        return mb_error_set(err, MB_ERR_NOMEM, "ao: out of memory");
    d->samples = (uint32_t)setup->resolved->samples;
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
    s->open = s->traced = 0;
}

static void ao_accumulate(mb_pass_run *run, const mb_pass_texel *texel, const mb_pass_sample *sample)
{
    const ao_data *d = run->data;
    ao_state *s = run->state;
    uint32_t n = mb_rays_of_sub(d->samples, d->kk, sample->sub);
    s->open += mb_ao_trace(run->setup->tracer, sample->hit, texel->index, d->first[sample->sub], n, d->total);
    s->traced += n;
    run->rays += n;
}

static int ao_end(mb_pass_run *run, const mb_pass_texel *texel)
{
    const ao_state *s = run->state;
    mb_pass_put(run->setup, MB_SIG_AO, texel->index,
                s->traced ? (float)((double)s->open / (double)s->traced) : 1.0f);
    return s->traced > 0;
}

/* Every covered sub-position's rays, as if every one hit. */
static uint64_t ao_rays(const mb_pass_estimate *e)
{
    const uint32_t kk = (uint32_t)(e->resolved->supersample * e->resolved->supersample);
    uint64_t rays = 0;
    for (uint32_t j = 0; j < kk; ++j)
        rays += e->covered_by_sub[j] * mb_rays_of_sub((uint32_t)e->resolved->samples, kk, j);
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
