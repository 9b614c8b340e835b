/* adaptive.h - adaptive AO sampling to an error target: a texel traces rays in doubling
 * batches until the half-width of its AO (a 95% interval where its rays disagree, 1 / T where
 * all T agree: below) falls to the target E, or the texel reaches samples_max (internal to
 * bake/).
 *
 * Schedule. The texel's ray count T runs samples_min, 2 samples_min, ... samples_max (powers of
 * two), so every stopping point is a whole prefix of 2^k points of the sampler's sequence: for
 * sobol a (0,k,2)-net, the best point set of that size. Whether to go on depends only on the
 * open counts of the texel's own rays, so the result is deterministic for any thread count.
 *
 * The estimator. The T rays are split into B = MB_ADAPTIVE_BLOCKS aligned blocks of T/B rays
 * (each itself a net for sobol). When some rays are open and some not, the half-width is
 *     h = max(c * t_(B-1) * s / sqrt(B), ln(20) / T),
 * where s is the standard deviation of the B block means, t_(B-1) = 2.365 Student's 97.5%
 * quantile for B - 1 = 7 degrees of freedom, and c the sampler's spread scale:
 * - random: c = 1. The blocks are independent, so this is the usual t interval (no binomial
 *   model needed).
 * - sobol: c = B^(-1/4) = 0.595. The blocks are parts of one net whose errors partly cancel, so
 *   their spread describes blocks of T/B rays, not the net of T: with the N^(-3/4) error of a
 *   scrambled net on a 0/1 integrand with a smooth edge, the net's error is B^(-3/4) of a block's
 *   where independent blocks' mean would be B^(-1/2). Unscaled, the interval over-stated the
 *   error by 1.44-1.73x (measured on the sculpt at 16-2048 rays, near B^(1/4) = 1.68) and
 *   covered 99.5-99.9% of texels instead of 95%.
 * The floor ln(20) / T (the "rule of three") keeps a lucky zero spread (every block with the
 * same count) from stopping a texel early: a disagreement the texel has seen once may cover a
 * share of up to ln(20) / T, with 95% confidence, of what its rays have not resolved yet.
 *
 * Texels whose T rays all agree (all open: flat open areas; or all blocked) get h = a / T, so
 * they stop at the first power of two T >= a / E. An occluder of share q of the cosine-weighted
 * hemisphere escapes T independent rays with probability (1 - q)^T <= e^(-qT):
 * - random: a = ln(20), the 95% bound for every q (the "rule of three").
 * - sobol: a = 1. A net's T points leave no elementary interval of area 1/T empty, so a compact
 *   occluder larger than about 8/T is always seen; what can escape is a thin one (a sliver at
 *   the horizon), and for any q the EXPECTED error of an all-open texel is at most
 *   max_q q e^(-qT) = 1 / (e T): h = 1 / T is 2.7 times that, though not a 95% bound for every
 *   q (an adversarial sliver of share 2 / T would escape up to 13.5% of the time). ln(20) / T
 *   made every near-open texel of a sculpt (most texels: AO 0.99-1 with no ray of the first
 *   hundreds blocked) take 3 / E rays, as many as a crevice, and the adaptive bake then saved
 *   no ray over a uniform one. Measured on the sculpt: all-open texels' RMS error is 0.35 / T,
 *   and 97.8-100% of texels lie within their own half-width (bench_accuracy).
 */
#ifndef MB_BAKE_ADAPTIVE_H
#define MB_BAKE_ADAPTIVE_H

#include "bake/ao.h"

#define MB_ADAPTIVE_BLOCKS 8

/* Resolved settings, shared read-only by all texels. */
typedef struct mb_adaptive {
    double target;        /* E, the 95% half-width to reach; > 0 */
    uint32_t samples_min; /* power of two, >= MB_ADAPTIVE_BLOCKS */
    uint32_t samples_max; /* power of two, >= samples_min */
    double spread_scale;  /* c above: B^(-1/4) for sobol, 1 for random */
    double agree_bound;   /* a above: 1 for sobol, ln(20) for random */
} mb_adaptive;

/* One texel's running counts; a plain value, one per texel being traced. */
typedef struct mb_adaptive_state {
    uint32_t rays;            /* rays traced in completed blocks */
    uint32_t open;            /* how many of them were open */
    uint32_t batch_end;       /* ray count the current batch completes */
    uint32_t blocks_filled;   /* blocks of the current layout holding counts */
    uint32_t block_open[MB_ADAPTIVE_BLOCKS]; /* open rays per aligned block of batch_end / B */
    double half_width;        /* after the last completed batch; 1 before the first */
    int done;
} mb_adaptive_state;

/* Validates and resolves the settings: target > 0 and finite; samples_min 0 -> 16 and
 * samples_max 0 -> 1024, both powers of two in MB_ADAPTIVE_BLOCKS..2^20, min <= max; the
 * sampler must be progressive (sobol or random: the stratified grid is laid out for one count,
 * so its prefixes are not stratified), and sets the spread scale from it. Usage errors name the
 * option. */
mb_result mb_adaptive_init(mb_adaptive *a, double target, int samples_min, int samples_max,
                           mb_sampler_kind sampler, mb_error *err);

/* Starts a texel: nothing traced, the first batch is samples_min rays. */
void mb_adaptive_start(const mb_adaptive *a, mb_adaptive_state *s);

/* The next run of rays to trace, sample indices [*first, *first + *count), one block; returns
 * 0 (and leaves them alone) when the texel is done. */
int mb_adaptive_next_run(const mb_adaptive *a, const mb_adaptive_state *s, uint32_t *first,
                         uint32_t *count);

/* Records how many rays of the run mb_adaptive_next_run gave were open. At the end of a batch it
 * updates half_width and decides: done when half_width <= target or rays == samples_max. */
void mb_adaptive_record(const mb_adaptive *a, mb_adaptive_state *s, uint32_t open);

/* The half-width of the estimate open / rays over block counts (the formulas above, with a's
 * spread scale); exposed for tests. blocks == MB_ADAPTIVE_BLOCKS, each of rays / blocks rays. */
double mb_adaptive_half_width(const mb_adaptive *a, const uint32_t *block_open, uint32_t blocks, uint32_t rays);

/* What one texel's adaptive trace found. */
typedef struct mb_adaptive_texel {
    uint32_t rays, open;  /* rays traced and open; AO = open / rays (rays 0 when no hits) */
    float half_width;     /* the final 95% half-width (0 when no hits) */
} mb_adaptive_texel;

/* Traces one texel adaptively from its projected sub-position hits (1 without supersampling):
 * each batch's rays are spread over the hits in contiguous ranges (hit j of h takes the j-th
 * h-th of the batch), so every sub-position gets rays in every batch and the union is the
 * sampler's prefix. Ray indices are the texel's own (0 .. rays-1); sampler counts are
 * samples_max. One mb_ao_trace per block (streams of 2 rays at samples_min 16): the bake
 * traces rows with mb_adaptive_trace_row, and this stays as the reference it is tested
 * against. Thread-safe; allocates nothing. */
void mb_adaptive_trace_texel(const mb_adaptive *a, const mb_ao_tracer *t, const mb_surface_hit *hits,
                             uint32_t hit_count, uint64_t texel, mb_adaptive_texel *out);

/* One texel of a row traced with mb_adaptive_trace_row: its hits (pointers, valid during the
 * call) and the running state, both the caller's. */
typedef struct mb_adaptive_row_texel {
    uint64_t texel;
    const mb_surface_hit *const *hits;
    uint32_t hit_count;
    uint32_t first_run, runs;  /* its runs in the current round (mb_adaptive_trace_row's own) */
    mb_adaptive_state state;
} mb_adaptive_row_texel;

/* Runs one batch can need per texel: its blocks cut by the hits' contiguous ranges. */
#define MB_ADAPTIVE_BATCH_RUNS(hit_count) ((hit_count) + MB_ADAPTIVE_BLOCKS)

/* Traces texels[0..count) adaptively together, in rounds: each round traces the current batch
 * of every texel not yet done with one mb_ao_trace_runs call (streams of up to 1024 rays), then
 * records it block by block (mb_adaptive_record). Each texel's rays, batches and decisions are
 * exactly mb_adaptive_trace_texel's on the same hits (a texel's decision reads only its own
 * rays), so out[k] is bit-identical to it. runs, open, block: scratch of
 * sum over texels of MB_ADAPTIVE_BATCH_RUNS(hit_count) entries. Thread-safe; allocates
 * nothing. */
void mb_adaptive_trace_row(const mb_adaptive *a, const mb_ao_tracer *t, mb_adaptive_row_texel *texels,
                           uint32_t count, mb_ao_run *runs, uint32_t *open, uint8_t *block,
                           mb_adaptive_texel *out);

#endif
