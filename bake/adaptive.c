/* adaptive.c - doubling batches, the block-spread half-width and the stopping rule. */
#include "bake/adaptive.h"

#include <math.h>

#define MB_ADAPTIVE_MAX_SAMPLES (1u << 20)
/* Student's t, 97.5% quantile, MB_ADAPTIVE_BLOCKS - 1 = 7 degrees of freedom. */
#define T_QUANTILE_7 2.364624
/* ln(20): the 95% one-sided bound on an unseen occluder's share after T rays is ln(20) / T. */
#define LN_20 2.995732
/* 8^(-1/4): the block spread of a net over-states its error by B^(1/4) (adaptive.h). */
#define NET_SPREAD_SCALE 0.594604

static int is_power_of_two(uint32_t x) { return x && !(x & (x - 1)); }

mb_result mb_adaptive_init(mb_adaptive *a, double target, int samples_min, int samples_max,
                           mb_sampler_kind sampler, mb_error *err)
{
    if (!(target > 0) || !isfinite(target))
        return mb_error_set(err, MB_ERR_USAGE, "ao error target %g: must be a number > 0", target);
    int lo = samples_min ? samples_min : 16, hi = samples_max ? samples_max : 1024;
    if (lo < MB_ADAPTIVE_BLOCKS || (uint32_t)lo > MB_ADAPTIVE_MAX_SAMPLES || !is_power_of_two((uint32_t)lo))
        return mb_error_set(err, MB_ERR_USAGE, "samples min %d: must be a power of two in %d..%u", samples_min,
                            MB_ADAPTIVE_BLOCKS, MB_ADAPTIVE_MAX_SAMPLES);
    if (hi < lo || (uint32_t)hi > MB_ADAPTIVE_MAX_SAMPLES || !is_power_of_two((uint32_t)hi))
        return mb_error_set(err, MB_ERR_USAGE, "samples max %d: must be a power of two in %d..%u", samples_max, lo,
                            MB_ADAPTIVE_MAX_SAMPLES);
    sampler = mb_sampler_resolve(sampler);
    if (sampler == MB_SAMPLER_STRATIFIED)
        return mb_error_set(err, MB_ERR_USAGE,
                            "adaptive sampling needs a progressive sampler (sobol or random), not stratified");
    a->target = target;
    a->samples_min = (uint32_t)lo;
    a->samples_max = (uint32_t)hi;
    a->spread_scale = sampler == MB_SAMPLER_SOBOL ? NET_SPREAD_SCALE : 1.0;
    a->agree_bound = sampler == MB_SAMPLER_SOBOL ? 1.0 : LN_20;
    return MB_OK;
}

void mb_adaptive_start(const mb_adaptive *a, mb_adaptive_state *s)
{
    s->rays = s->open = 0;
    s->batch_end = a->samples_min;
    s->blocks_filled = 0;
    for (int b = 0; b < MB_ADAPTIVE_BLOCKS; ++b)
        s->block_open[b] = 0;
    s->half_width = 1.0;
    s->done = 0;
}

int mb_adaptive_next_run(const mb_adaptive *a, const mb_adaptive_state *s, uint32_t *first, uint32_t *count)
{
    (void)a;
    if (s->done)
        return 0;
    /* Blocks are batch_end / B long; the batch's first block starts where the traced rays end. */
    *count = s->batch_end / MB_ADAPTIVE_BLOCKS;
    *first = s->rays;
    return 1;
}

double mb_adaptive_half_width(const mb_adaptive *a, const uint32_t *block_open, uint32_t blocks, uint32_t rays)
{
    if (!rays || blocks < 2)
        return 1.0;
    uint32_t open = 0;
    for (uint32_t b = 0; b < blocks; ++b)
        open += block_open[b];
    if (open == 0 || open == rays)
        return a->agree_bound / rays;
    const double per_block = (double)rays / blocks;
    double mean = (double)open / rays, ss = 0;
    for (uint32_t b = 0; b < blocks; ++b) {
        double d = block_open[b] / per_block - mean;
        ss += d * d;
    }
    double spread = a->spread_scale * T_QUANTILE_7 * sqrt(ss / (blocks - 1) / blocks);
    double floor = LN_20 / rays;
    return spread > floor ? spread : floor;
}

void mb_adaptive_record(const mb_adaptive *a, mb_adaptive_state *s, uint32_t open)
{
    if (s->done)
        return;
    s->block_open[s->blocks_filled++] = open;
    s->rays += s->batch_end / MB_ADAPTIVE_BLOCKS;
    s->open += open;
    if (s->blocks_filled < MB_ADAPTIVE_BLOCKS)
        return;
    s->half_width = mb_adaptive_half_width(a, s->block_open, MB_ADAPTIVE_BLOCKS, s->rays);
    if (s->half_width <= a->target || s->rays >= a->samples_max) {
        s->done = 1;
        return;
    }
    /* Double: pairs of blocks merge into the first half (aligned blocks of twice the size), the
     * next batch's rays fill the second half. */
    for (int b = 0; b < MB_ADAPTIVE_BLOCKS / 2; ++b)
        s->block_open[b] = s->block_open[2 * b] + s->block_open[2 * b + 1];
    s->blocks_filled = MB_ADAPTIVE_BLOCKS / 2;
    s->batch_end *= 2;
}

/* The rays [*lo, *hi) of the current batch that hit j of h takes: the batch [b0, b1) spread
 * over the hits in contiguous ranges. */
static void batch_share(const mb_adaptive *a, const mb_adaptive_state *s, uint32_t j, uint32_t h, uint32_t *lo,
                        uint32_t *hi)
{
    const uint32_t b1 = s->batch_end, b0 = b1 == a->samples_min ? 0 : b1 / 2;
    *lo = b0 + (uint32_t)((uint64_t)(b1 - b0) * j / h);
    *hi = b0 + (uint32_t)((uint64_t)(b1 - b0) * (j + 1) / h);
}

void mb_adaptive_trace_texel(const mb_adaptive *a, const mb_ao_tracer *t, const mb_surface_hit *hits,
                             uint32_t hit_count, uint64_t texel, mb_adaptive_texel *out)
{
    out->rays = out->open = 0;
    out->half_width = 0;
    if (!hit_count)
        return;
    mb_adaptive_state s;
    mb_adaptive_start(a, &s);
    uint32_t first, count;
    while (mb_adaptive_next_run(a, &s, &first, &count)) {
        /* The run (one block) takes its intersection with each hit's share of the batch. */
        uint32_t open = 0;
        for (uint32_t j = 0; j < hit_count; ++j) {
            uint32_t lo, hi;
            batch_share(a, &s, j, hit_count, &lo, &hi);
            lo = lo > first ? lo : first;
            hi = hi < first + count ? hi : first + count;
            if (lo < hi)
                open += mb_ao_trace(t, &hits[j], texel, lo, hi - lo, a->samples_max);
        }
        mb_adaptive_record(a, &s, open);
    }
    out->rays = s.rays;
    out->open = s.open;
    out->half_width = (float)s.half_width;
}

/* Appends the runs of the texel's untraced blocks of its current batch: each block cut by the
 * hits' shares, as mb_adaptive_trace_texel cuts it; block[r] is run r's block, 0 = the first
 * untraced. Returns the runs appended. */
static uint32_t batch_runs(const mb_adaptive *a, const mb_adaptive_row_texel *x, mb_ao_run *runs, uint8_t *block)
{
    const mb_adaptive_state *s = &x->state;
    const uint32_t size = s->batch_end / MB_ADAPTIVE_BLOCKS;
    uint32_t n = 0;
    /* Hit by hit, so each hit's runs follow on and mb_ao_trace_runs sets them up once. */
    for (uint32_t j = 0; j < x->hit_count; ++j) {
        uint32_t share_lo, share_hi;
        batch_share(a, s, j, x->hit_count, &share_lo, &share_hi);
        for (uint32_t b = 0; b < MB_ADAPTIVE_BLOCKS - s->blocks_filled; ++b) {
            const uint32_t first = s->rays + b * size;
            const uint32_t lo = share_lo > first ? share_lo : first;
            const uint32_t hi = share_hi < first + size ? share_hi : first + size;
            if (lo < hi) {
                runs[n] = (mb_ao_run){x->hits[j], x->texel, lo, hi - lo, a->samples_max};
                block[n++] = (uint8_t)b;
            }
        }
    }
    return n;
}

void mb_adaptive_trace_row(const mb_adaptive *a, const mb_ao_tracer *t, mb_adaptive_row_texel *texels,
                           uint32_t count, mb_ao_run *runs, uint32_t *open, uint8_t *block,
                           mb_adaptive_texel *out)
{
    for (uint32_t k = 0; k < count; ++k) {
        mb_adaptive_start(a, &texels[k].state);
        texels[k].state.done = texels[k].hit_count == 0;
    }
    for (;;) {
        uint32_t run_count = 0;
        for (uint32_t k = 0; k < count; ++k) {
            mb_adaptive_row_texel *x = &texels[k];
            x->first_run = run_count;
            x->runs = x->state.done ? 0 : batch_runs(a, x, runs + run_count, block + run_count);
            run_count += x->runs;
        }
        if (!run_count)
            break;
        mb_ao_trace_runs(t, runs, run_count, open);
        for (uint32_t k = 0; k < count; ++k) {
            mb_adaptive_row_texel *x = &texels[k];
            if (!x->runs)
                continue;
            uint32_t block_open[MB_ADAPTIVE_BLOCKS] = {0};
            for (uint32_t r = x->first_run; r < x->first_run + x->runs; ++r)
                block_open[block[r]] += open[r];
            const uint32_t blocks = MB_ADAPTIVE_BLOCKS - x->state.blocks_filled;
            for (uint32_t b = 0; b < blocks; ++b)
                mb_adaptive_record(a, &x->state, block_open[b]);
        }
    }
    for (uint32_t k = 0; k < count; ++k) {
        const mb_adaptive_state *s = &texels[k].state;
        const int traced = texels[k].hit_count > 0;
        out[k].rays = traced ? s->rays : 0;
        out[k].open = traced ? s->open : 0;
        out[k].half_width = traced ? (float)s->half_width : 0.0f;
    }
}
