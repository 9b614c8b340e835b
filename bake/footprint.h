/* footprint.h - the texel footprint: where a signal that averages over a texel reads the high
 * poly (internal to bake/).
 *
 * What a texel's value means: the integral, over the texel's footprint, of the quantity the
 * signal reads on the high poly, divided by the footprint's area. The footprint is the texel's
 * UV square carried onto the high poly by the projection (project.h): each point of the square
 * lies on the low poly and projects to one point of the high poly. The filter is a box: every
 * point of the square weighs the same, as a texel of a mip level averages the texels under it.
 * Points of the square that no low-poly triangle covers are not part of the footprint; points
 * whose projection misses are left out of the mean as well.
 *
 * The estimator: `count` positions per texel, the first `count` points of the Sobol
 * (0,2)-sequence Owen-scrambled per texel (sampler.h's machinery, keyed by the bake's seed,
 * the texel and the footprint's own dimension, so the positions are unrelated to AO's
 * directions), rasterized onto the low poly (mb_raster_tile_points) and projected like every
 * other sample position. Each position is uniform over the square, so the mean over the hits
 * is an unbiased estimate of the texel's integral (of a linear quantity; normal variance's
 * length of the mean normal has a bias of order 1/count); with a power of two the positions of
 * every texel form a (0,m,2)-net: each of its count elementary intervals holds one. Positions
 * depend only on (seed, texel index, count): the same for any thread count, tile size or shard.
 *
 * Refinement: a texel whose first `count` hits leave a pass that reads the footprint unsure
 * (its refine hook, pass.h: normal-variance asks for all of them where the hits' normals
 * spread, their mean length below 1 - MB_FOOTPRINT_REFINE_SPREAD, and for
 * MB_FOOTPRINT_SHIFTED where the smoothness moves far from its base) takes the next positions
 * of the same sequence, up to `refined` at most (MB_FOOTPRINT_SAMPLES_REFINED; a bake given a
 * count keeps it everywhere), so its positions are the first points of its sequence, again a
 * net at a power of two. Smooth texels, most of a real sculpt's, keep `count`; detail finer than a texel, where the
 * few positions err most, gets the many. The decision reads only the texel's own hits, so it
 * is the same for any thread count, tile size or shard too.
 */
#ifndef MB_BAKE_FOOTPRINT_H
#define MB_BAKE_FOOTPRINT_H

#include "bake/project.h"
#include "bake/raster.h"
#include "bake/sampler.h"

/* The spread 1 - l of a texel's first positions' normals above which normal-variance refines
 * it to MB_FOOTPRINT_SAMPLES_REFINED positions (maskbake.h): l = 0.996 is an added alpha^2 of
 * about 2e-3, 0.004 in smoothness at base 0.5. Chosen on the demo (docs/benchmarks.md), so the
 * bake's seconds stay within 2x the 4 x 4 grid's. */
#define MB_FOOTPRINT_REFINE_SPREAD 4e-3

/* A texel whose first positions do not spread that much but move its smoothness more than
 * MB_FOOTPRINT_REFINE_SHIFT from its base (a glossy base magnifies a small spread) takes
 * MB_FOOTPRINT_SHIFTED positions: its normals are smooth, where the net converges fast. */
#define MB_FOOTPRINT_REFINE_SHIFT 0.025
#define MB_FOOTPRINT_SHIFTED 64u

typedef struct mb_footprint {
    uint32_t count;     /* positions per texel, >= 1 */
    uint32_t refined;   /* positions of a refined texel, >= count (== count: never refined) */
    mb_sampler sampler; /* Owen-scrambled Sobol, keyed by the footprint's seed */
} mb_footprint;

/* Sets up the footprint of a bake with this seed and count positions per texel; with refine,
 * a texel whose first positions spread takes MB_FOOTPRINT_SAMPLES_REFINED (refined = the
 * larger of the two), else none does (refined = count). */
void mb_footprint_init(mb_footprint *f, uint64_t seed, uint32_t count, int refine);

/* The offsets, in [0, 1)^2 within the texel, of positions first .. first + n - 1 of the texel
 * with row-major map index `texel` (y * width + x), into out[0 .. n). */
void mb_footprint_offsets_range(const mb_footprint *f, uint64_t texel, uint32_t first, uint32_t n, double (*out)[2]);

/* The count offsets of the texel's first positions (mb_footprint_offsets_range from 0). */
void mb_footprint_offsets(const mb_footprint *f, uint64_t texel, double (*out)[2]);

/* The length l of a texel's mean unit normal from n normals summing to sum with squared
 * lengths summing to norm2, the first n_first of them (the texel's first half of positions, a
 * net of its own) summing to first. |sum / n|^2 errs high by the variance of the mean, and
 * l^2 = |sum / n|^2 - c with c the smaller of two estimates of it: the normals' own scatter,
 * (norm2 / n - |sum / n|^2) / (n - 1), right for independent positions but too large where the
 * net resolves smooth normals (l would err low there), and the halves' disagreement,
 * |m1 - m2|^2 n_first n_second / n^2, near zero there. n = 1: the plain length. Equal
 * axis-aligned normals give exactly 1; 0 when nothing is left. */
double mb_footprint_mean_length(const double sum[3], double norm2, uint32_t n, const double first[3], uint32_t n_first);

/* The positions count .. total - 1 (total <= refined) of texel (x, y) of tile `tile`,
 * rasterized onto the low poly: samples gets total - count entries, offsets is scratch of as
 * many. */
void mb_footprint_refined_texel(const mb_footprint *f, const mb_mesh *low, const mb_raster_bins *bins, int tile,
                                int x, int y, uint32_t total, double (*offsets)[2], mb_texel_sample *samples);

/* Rasterizes tile `tile` of a width-texel-wide map at the footprint's positions: samples gets
 * tile_w * tile_h * count entries (texel-major, as mb_raster_tile_points), offsets is scratch
 * of as many. Pure function of its inputs; safe to call concurrently for different tiles. */
void mb_footprint_tile(const mb_footprint *f, const mb_mesh *low, const mb_raster_bins *bins, int tile,
                       double (*offsets)[2], mb_texel_sample *samples, mb_raster_tile_stats *stats);

#endif
