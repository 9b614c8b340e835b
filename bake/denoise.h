/* denoise.h - the texel-space denoiser of ray-estimated signals (internal to bake/).
 *
 * A texel's AO is a binomial mean of its own rays, so its noise is known from its samples, and
 * neighbouring texels of one UV island that see the same surface see nearly the same
 * hemisphere. The filter is an edge-avoiding a-trous wavelet (Dammertz et al. 2010) with a
 * variance-driven value weight (as in SVGF, Schied et al. 2017): a few iterations of a 5 x 5
 * B3-spline kernel at growing steps, each neighbour weighted by
 *   - the same UV island, and valid (covered, and its projection hit): else never mixed;
 *   - the hit normals' agreement, (max(0, n_i . n_j))^normal_power (none facing away);
 *   - the hit positions: the 3D distance against the UV distance times the texel's own size on
 *     the surface, so a seam, a step or a fold between the two hits (far apart on the high poly
 *     though near in the atlas) stops the filter;
 *   - the values: exp(-|a_i - a_j| / (value_sigma * sqrt(var_i + var_j))), var the estimate's
 *     variance, carried through the iterations (sum w^2 var / (sum w)^2). AO's variance is
 *     binomial; a signal whose features the guides do not see (thickness: a rib behind a flat
 *     face) brings its own from its samples and is filtered as a set of its own, by its own
 *     values, so texels average only where their values agree within noise.
 * A tap's position and value terms are one exponential of their exponents' sum
 * (mb_denoise_exp_neg), four texels at a time with AVX2 where the CPU has it (the same bits as
 * the portable path).
 * It runs before padding on unpadded planes, texel by texel from the previous iteration's
 * planes in double sums, so the result is the same bits for any thread count, and a plane of
 * one value (an open plane's AO of exactly 1) keeps that value exactly.
 */
#ifndef MB_BAKE_DENOISE_H
#define MB_BAKE_DENOISE_H

#include "maskbake.h"

#include "bake/project.h"
#include "bake/raster.h"

/* The denoiser's entry in the plan and in mb_bake_stats.passes (it traces no rays). */
#define MB_DENOISE_PASS_NAME "denoise"

/* The baked signals the denoiser filters under st (st->denoise on) given the planned passes
 * (flags as mb_pass_select sets them): the denoised signals of the planned passes that read the
 * projection; of those weighed by AO's values (mb_pass.denoise_weights MB_DENOISE_BY_AO), none
 * when AO is not among them (plan.c). */
mb_signal_set mb_denoised_signals(const mb_bake_stats *st, const int flags[MB_MAX_PASSES]);

/* What the bake knows of each texel, gathered during the tile loop when a denoised signal is
 * baked (about 32 bytes a texel). */
typedef struct mb_denoise_guides {
    int width, height;
    float *position[3];   /* x, y, z planes: the mean of its sample positions' projection hits */
    float *normal[3];     /* x, y, z planes: the mean of their shading normals, unit (0 where invalid) */
    uint32_t *triangle;   /* the low-poly triangle of its first covered sample position, then
                             (mb_denoise_run) its UV island; MB_NO_TRIANGLE where uncovered */
} mb_denoise_guides;

/* Allocates zeroed guides for a width x height map (triangle set to MB_NO_TRIANGLE). */
mb_result mb_denoise_guides_alloc(mb_denoise_guides *g, int width, int height, mb_error *err);
void mb_denoise_guides_free(mb_denoise_guides *g);

/* Records texel `index`'s guides from its kk sample positions (samples[j], hits[j] valid where
 * hit[j] is nonzero). Thread-safe for distinct texels. */
void mb_denoise_guides_texel(mb_denoise_guides *g, size_t index, const mb_texel_sample *samples,
                             const mb_surface_hit *hits, const uint8_t *hit, uint32_t kk);

/* The filter's parameters; mb_denoise_default_params gives the measured defaults. */
typedef struct mb_denoise_params {
    int iterations;       /* a-trous levels: steps 1, 2, 4, ...; the kernel reaches 2^(it+1) - 2 texels */
    int normal_power;     /* exponent of the normals' cosine */
    double position_sigma;/* tolerated ratio of 3D distance to (UV distance x texel size) */
    double value_sigma;   /* value difference in units of the pair's standard deviation */
    int portable;         /* 1: the portable path alone, not the AVX2 one (the same bits: for tests) */
} mb_denoise_params;

void mb_denoise_default_params(mb_denoise_params *p);

/* A tap's weight factor exp(-x) for x >= 0 as the filter computes it: within 2 ulp (4.5e-16) of
 * exp(-x) up to x = 40, and 0 beyond (a weight that moves no sum). */
double mb_denoise_exp_neg(double x);

/* Planes filtered with one set of weights: the guides' terms times a value term on planes[0]
 * (values in [0, 1]) and the variance of its estimate. */
typedef struct mb_denoise_set {
    float *planes[8];
    int count;              /* 1 to 8 */
    /* planes[0]'s estimate's variance per texel (thickness: its chords' sample variance over
     * their count), or NULL: planes[0] is a mean of 0/1 rays (AO), whose binomial variance
     * follows from its value and ray count. */
    const float *variance;
} mb_denoise_set;

/* At most this many sets are filtered in one run (they share the guides' terms per tap). */
#define MB_DENOISE_MAX_SETS 4

/* Filters the planes of sets[0..set_count) of a width x height map in place, each set with its
 * own weights: the guides' terms (island, normals, positions), the same for every set, times
 * the set's value term on its planes[0] against the noise of the estimates, pooled over each
 * texel's 3 x 3 neighbours of its island. valid[i] nonzero where the texel holds an estimate;
 * rays[i] (or all `samples` when rays is NULL) the rays it took, read for the sets without a
 * variance plane. low is the low poly (its UV islands are labelled here). threads as OpenMP's;
 * the result does not depend on it. MB_ERR_NOMEM on failure, planes untouched. */
mb_result mb_denoise_run(const mb_denoise_set *sets, int set_count, const uint8_t *valid, const float *rays,
                         int samples, mb_denoise_guides *g, const mb_mesh *low, const mb_denoise_params *params,
                         int threads, mb_error *err);

/* Renormalises the unit vector that planes xyz[0..3) store as v * 0.5 + 0.5 at every valid
 * texel, after a filter averaged it (a zero mean is left as it is). */
void mb_denoise_renormalize(float *const xyz[3], const uint8_t *valid, size_t texels);

#endif
