/* adaptive.h - adaptive AO sampling to an error target: a texel traces rays in doubling
 * batches until the 95% confidence half-width of its AO falls to the target E (or the texel
 * reaches samples_max) (internal to bake/).
 *
 * Schedule. The texel's ray count T runs samples_min, 2 samples_min, ... samples_max (powers of
 * two), so every stopping point is a whole prefix of 2^k points of the sampler's sequence: for
 * sobol a (0,k,2)-net, the best point set of that size. Whether to go on depends only on the
 * open counts of the texel's own rays, so the result is deterministic for any thread count.
 *
 * The estimator. The T rays are split into B = MB_ADAPTIVE_BLOCKS aligned blocks of T/B rays
 * (each itself a net for sobol); the half-width is
 *     h = max(t_(B-1) * s / sqrt(B), ln(20) / T),
 * where s is the standard deviation of the B block means and t_(B-1) = 2.365 Student's 97.5%
 * quantile for B - 1 = 7 degrees of freedom.
 * - The spread term is honest for QMC. For independent random rays the blocks are independent,
 *   so this is the usual t interval (it needs no binomial model). For a net the blocks are
 *   parts of one stratified set whose errors partly cancel (they are negatively correlated), so
 *   the spread of the block means over-states the error of their mean: h is conservative (by
 *   about B^(1/4) = 1.7x when the error falls as N^-3/4), and the estimate keeps the accuracy
 *   of the full net. A binomial (Wilson) width would over-state a net's error far more (4x at
 *   256 rays on the well) and never stop in crevices.
 * - The floor ln(20) / T (the "rule of three") makes the texel's agreement honest when every ray
 *   agrees: if an occluder covers a fraction q of the cosine-weighted hemisphere, T rays all
 *   miss it with probability at most (1 - q)^T <= e^(-qT) (stratification only lowers it), so
 *   after T open rays q <= ln(20) / T with 95% confidence. The same floor keeps a lucky zero
 *   spread (every block with the same count) from stopping a texel early. It also means no
 *   texel stops before T >= 3 / E: open flats stop at the first power of two past 3 / E, while
 *   crevices go on up to samples_max.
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
 * so its prefixes are not stratified). Usage errors name the option. */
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

/* The 95% half-width of the estimate open / rays over block counts (the formula above);
 * exposed for tests. blocks == MB_ADAPTIVE_BLOCKS, each of rays / blocks rays. */
double mb_adaptive_half_width(const uint32_t *block_open, uint32_t blocks, uint32_t rays);

/* What one texel's adaptive trace found. */
typedef struct mb_adaptive_texel {
    uint32_t rays, open;  /* rays traced and open; AO = open / rays (rays 0 when no hits) */
    float half_width;     /* the final 95% half-width (0 when no hits) */
} mb_adaptive_texel;

/* Traces one texel adaptively from its projected sub-position hits (1 without supersampling):
 * each batch's rays are spread over the hits in contiguous ranges (hit j of h takes the j-th
 * h-th of the batch), so every sub-position gets rays in every batch and the union is the
 * sampler's prefix. Ray indices are the texel's own (0 .. rays-1); sampler counts are
 * samples_max. Thread-safe; allocates nothing. */
void mb_adaptive_trace_texel(const mb_adaptive *a, const mb_ao_tracer *t, const mb_surface_hit *hits,
                             uint32_t hit_count, uint64_t texel, mb_adaptive_texel *out);

#endif
