/* pass_ao.c - ambient occlusion (bake/ao.c) at each sample position's hit.
 *
 * Where a texel's rays go comes from the sampler the options resolved (bake/sampler.h): ray i of
 * a texel uses sample point i of the point set keyed by the texel's index, so no value depends
 * on the tile size or the thread.
 *
 * A fixed count (ao_error 0): the texel's `samples` rays are spread over its K x K
 * sub-positions: sub-position j gets mb_rays_of_sub(samples, K*K, j) rays, ray i counted over
 * all its sub-positions, covered or not. The texel's AO is the open fraction over the rays of
 * its sub-positions that hit the high poly; without any, 1 (unoccluded). accumulate and end only
 * queue a row's rays; row_end traces them as streams of neighbouring texels' rays
 * (mb_ao_trace_runs: the same answer for each ray) and writes the row's texels.
 *
 * Adaptive (ao_error > 0): accumulate only keeps the texel's hits, in sub-position order; end
 * queues the texel; row_end traces the row's texels in doubling batches until each one's 95%
 * half-width reaches the target or samples_max (bake/adaptive.h), in rounds that trace every
 * unfinished texel's next batch as one set of streams (mb_adaptive_trace_row), and records rays
 * and half-width in setup->ao_rays / ao_error. The decision reads only the texel's own rays, so
 * it is as deterministic as the fixed count, and the same as tracing texel by texel.
 *
 * Bent normal (MB_INPUT_AO_BENT, fixed count only): when the bent-normal planes are requested,
 * row_end also sums each texel's open ray directions (mb_ao_trace_runs_bent: the same rays, so no
 * ray is added) and leaves the unit mean, in the world frame, in those planes (the hit's shading
 * normal where no ray was open); the bent-normal pass, later in the same row, turns it into the
 * map's encoding. */
#include "bake/adaptive.h"
#include "bake/pass.h"

#include <math.h>
#include <stdlib.h>

typedef struct ao_data {
    mb_adaptive adaptive;        /* target 0: a fixed count */
    uint32_t samples, kk, total; /* rays per texel asked, sub-positions, rays per texel traced */
    int bent;                    /* the bent-normal planes are requested */
    uint32_t first[];            /* kk entries: index of sub-position j's first ray */
} ao_data;

/* A fixed count's texel waiting for its row's rays. */
typedef struct ao_pending {
    size_t index;                /* the texel */
    uint32_t first_run, runs;    /* its runs in ao_row.run */
    uint32_t traced;             /* rays of those runs */
} ao_pending;

/* The queued rays (fixed count) or texels (adaptive) of the current row (per-tile scratch). */
typedef struct ao_row {
    uint32_t run_count, texel_count, hit_count;
    mb_ao_run *run;              /* up to tile_w * (K^2 + MB_ADAPTIVE_BLOCKS): fixed, one per hit
                                    sub-position; adaptive, a round's runs */
    uint32_t *open;              /* run_count: each run's open rays */
    double (*bent)[3];           /* run_count when bent: each run's sum of open directions */
    ao_pending *texel;           /* fixed: up to tile_w */
    /* Adaptive only (else NULL): */
    mb_adaptive_row_texel *adaptive; /* up to tile_w */
    const mb_surface_hit **hit;  /* up to tile_w * K^2: the row's hits, texel by texel */
    mb_adaptive_texel *found;    /* tile_w */
    uint8_t *block;              /* like open: each run's block */
} ao_row;

typedef struct ao_state {
    uint32_t traced;             /* fixed count */
    uint32_t first_run;          /* fixed count: the texel's first run in ao_row.run */
    uint32_t first_hit;          /* adaptive: the texel's first hit in ao_row.hit */
} ao_state;

static mb_result ao_prepare(const mb_bake_setup *setup, void **data, mb_error *err)
{
    const mb_bake_stats *st = setup->resolved;
    const uint32_t kk = (uint32_t)(st->supersample * st->supersample);
    ao_data *d = malloc(sizeof *d + kk * sizeof d->first[0]);
    if (!d)
        return mb_error_set(err, MB_ERR_NOMEM, "ao: out of memory");
    d->adaptive = (mb_adaptive){0};
    d->bent = setup->planes[MB_SIG_BENT_NORMAL_X] != NULL;
    if (d->bent && st->ao_error > 0) {
        free(d);
        return mb_error_set(err, MB_ERR_USAGE, "bent-normal: not with adaptive AO (--ao-error); give a fixed --samples");
    }
    if (st->ao_error > 0) {
        mb_result r = mb_adaptive_init(&d->adaptive, st->ao_error, st->samples_min, st->samples_max, st->sampler, err);
        if (r != MB_OK) {
            free(d);
            return r;
        }
    }
    d->samples = (uint32_t)st->samples;
    d->kk = kk;
    d->total = mb_rays_first_of_subs(d->samples, kk, d->first);
    *data = d;
    return MB_OK;
}

/* The scratch's layout for tiles tile_w wide: the header, then its arrays in order of
 * alignment; row (when given) gets their addresses. Returns its size. */
static size_t ao_row_layout(size_t kk, size_t tile_w, int adaptive, int bent, ao_row *row)
{
    const size_t runs = tile_w * (kk + (adaptive ? MB_ADAPTIVE_BLOCKS : 0));
    const size_t sizes[] = {
        bent ? runs * sizeof(double[3]) : 0,
        runs * sizeof(mb_ao_run),
        adaptive ? tile_w * sizeof(mb_adaptive_row_texel) : 0,
        adaptive ? tile_w * kk * sizeof(const mb_surface_hit *) : 0,
        adaptive ? 0 : tile_w * sizeof(ao_pending),
        adaptive ? tile_w * sizeof(mb_adaptive_texel) : 0,
        runs * sizeof(uint32_t),
        adaptive ? runs : 0,
    };
    char *base = row ? (char *)(row + 1) : NULL;
    void *at[sizeof sizes / sizeof sizes[0]];
    size_t size = 0;
    for (size_t i = 0; i < sizeof sizes / sizeof sizes[0]; ++i) {
        at[i] = sizes[i] && base ? base + size : NULL;
        size += sizes[i];
    }
    if (row) {
        row->bent = at[0];
        row->run = at[1];
        row->adaptive = at[2];
        row->hit = at[3];
        row->texel = at[4];
        row->found = at[5];
        row->open = at[6];
        row->block = at[7];
    }
    return sizeof(ao_row) + size;
}

static size_t ao_scratch_size(const mb_bake_setup *setup, int tile_w, int tile_h)
{
    (void)tile_h;
    const size_t kk = (size_t)setup->resolved->supersample * (size_t)setup->resolved->supersample;
    return ao_row_layout(kk, (size_t)tile_w, setup->resolved->ao_error > 0,
                         setup->planes[MB_SIG_BENT_NORMAL_X] != NULL, NULL);
}

/* The scratch's arrays for this tile's width (at most the width it was sized for), laid out
 * after its header; the row starts empty. */
static void ao_tile_begin(mb_pass_run *run, const mb_pass_tile *tile)
{
    const ao_data *d = run->data;
    ao_row *row = run->scratch;
    row->run_count = row->texel_count = row->hit_count = 0;
    ao_row_layout(d->kk, (size_t)tile->w, d->adaptive.target > 0, d->bent, row);
}

static void ao_begin(mb_pass_run *run, const mb_pass_texel *texel)
{
    (void)texel;
    ao_state *s = run->state;
    const ao_row *row = run->scratch;
    s->traced = 0;
    s->first_run = row->run_count;
    s->first_hit = row->hit_count;
}

static void ao_accumulate(mb_pass_run *run, const mb_pass_texel *texel, const mb_pass_sample *sample)
{
    const ao_data *d = run->data;
    ao_state *s = run->state;
    ao_row *row = run->scratch;
    if (d->adaptive.target > 0) {
        row->hit[row->hit_count++] = sample->hit; /* valid until row_end (pass.h) */
        return;
    }
    uint32_t n = mb_rays_of_sub(d->samples, d->kk, sample->sub);
    row->run[row->run_count++] = (mb_ao_run){sample->hit, texel->index, d->first[sample->sub], n, d->total};
    s->traced += n;
    run->rays += n;
}

/* The AO of `traced` rays of which `open` found no occluder; 1 (unoccluded) without rays. */
static float ao_value(uint32_t open, uint32_t traced)
{
    return traced ? (float)((double)open / (double)traced) : 1.0f;
}

static int ao_end(mb_pass_run *run, const mb_pass_texel *texel)
{
    const ao_data *d = run->data;
    ao_state *s = run->state;
    ao_row *row = run->scratch;
    if (d->adaptive.target > 0) {
        const uint32_t hits = row->hit_count - s->first_hit;
        row->adaptive[row->texel_count++] =
            (mb_adaptive_row_texel){.texel = texel->index, .hits = row->hit + s->first_hit, .hit_count = hits};
        return hits > 0; /* every texel with a hit traces samples_min >= 8 rays */
    }
    row->texel[row->texel_count++] =
        (ao_pending){texel->index, s->first_run, row->run_count - s->first_run, s->traced};
    return s->traced > 0;
}

/* Adaptive: traces the row's texels together in rounds and writes them. */
static void ao_adaptive_row_end(mb_pass_run *run, const ao_data *d, ao_row *row)
{
    mb_adaptive_trace_row(&d->adaptive, run->setup->tracer, row->adaptive, row->texel_count, row->run, row->open,
                          row->block, row->found);
    for (uint32_t k = 0; k < row->texel_count; ++k) {
        const size_t index = (size_t)row->adaptive[k].texel;
        const mb_adaptive_texel *at = &row->found[k];
        run->rays += at->rays;
        run->setup->ao_rays[index] = (float)at->rays;
        run->setup->ao_error[index] = at->half_width;
        mb_pass_put(run->setup, MB_SIG_AO, index, ao_value(at->open, at->rays));
    }
    row->texel_count = row->hit_count = 0;
}

/* The unit mean of texel t's open directions (world frame) into the bent-normal planes. */
static void put_bent(const mb_bake_setup *setup, const ao_row *row, const ao_pending *t)
{
    double b[3] = {0, 0, 0};
    for (uint32_t r = t->first_run; r < t->first_run + t->runs; ++r)
        for (int c = 0; c < 3; ++c)
            b[c] += row->bent[r][c];
    double len = sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
    if (!(len > 0) && t->runs) { /* every ray occluded: the surface's own normal */
        const float *n = row->run[t->first_run].hit->shading_normal;
        b[0] = n[0], b[1] = n[1], b[2] = n[2], len = 1;
    }
    static const mb_signal sig[3] = {MB_SIG_BENT_NORMAL_X, MB_SIG_BENT_NORMAL_Y, MB_SIG_BENT_NORMAL_Z};
    for (int c = 0; c < 3; ++c)
        setup->planes[sig[c]][t->index] = len > 0 ? (float)(b[c] / len) : 0.0f;
}

static void ao_row_end(mb_pass_run *run)
{
    const ao_data *d = run->data;
    ao_row *row = run->scratch;
    if (d->adaptive.target > 0) {
        ao_adaptive_row_end(run, d, row);
        return;
    }
    mb_ao_trace_runs_bent(run->setup->tracer, row->run, row->run_count, row->open, row->bent);
    for (uint32_t k = 0; k < row->texel_count; ++k) {
        const ao_pending *t = &row->texel[k];
        uint32_t open = 0;
        for (uint32_t r = t->first_run; r < t->first_run + t->runs; ++r)
            open += row->open[r];
        mb_pass_put(run->setup, MB_SIG_AO, t->index, ao_value(open, t->traced));
        if (d->bent)
            put_bent(run->setup, row, t);
    }
    row->run_count = row->texel_count = 0;
}

/* Every covered sub-position's rays, as if every one hit. Adaptive: samples_max for every
 * texel with a covered sub-position (at most the covered positions, at most every texel). */
static uint64_t ao_rays(const mb_pass_estimate *e)
{
    const mb_bake_stats *st = e->resolved;
    const uint32_t kk = (uint32_t)(st->supersample * st->supersample);
    uint64_t positions = 0;
    for (uint32_t j = 0; j < kk; ++j)
        positions += e->covered_by_sub[j];
    if (st->ao_error > 0)
        return (positions < st->texels ? positions : st->texels) * (uint64_t)st->samples_max;
    return mb_pass_estimate_spread(e);
}

const mb_pass mb_pass_ao = {
    .name = "ao",
    .reads = MB_INPUT_HIGH | MB_INPUT_PROJECTION,
    .provides = MB_INPUT_AO_BENT,
    .traces_rays = 1,
    .rays_tally = MB_RAYS_AO,
    .writes = MB_SIGNAL_BIT(MB_SIG_AO),
    .denoised = MB_SIGNAL_BIT(MB_SIG_AO),
    .state_size = sizeof(ao_state),
    .scratch_size = ao_scratch_size,
    .prepare = ao_prepare,
    .release = free,
    .tile_begin = ao_tile_begin,
    .begin = ao_begin,
    .accumulate = ao_accumulate,
    .end = ao_end,
    .row_end = ao_row_end,
    .estimate_rays = ao_rays,
};
