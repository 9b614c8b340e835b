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
 */
#ifndef MB_BAKE_FOOTPRINT_H
#define MB_BAKE_FOOTPRINT_H

#include "bake/raster.h"
#include "bake/sampler.h"

typedef struct mb_footprint {
    uint32_t count;     /* positions per texel, >= 1 */
    mb_sampler sampler; /* Owen-scrambled Sobol, keyed by the footprint's seed */
} mb_footprint;

/* Sets up the footprint of a bake with this seed and count positions per texel. */
void mb_footprint_init(mb_footprint *f, uint64_t seed, uint32_t count);

/* The count offsets, in [0, 1)^2 within the texel, of the texel with row-major map index
 * `texel` (y * width + x), into out[0 .. count). */
void mb_footprint_offsets(const mb_footprint *f, uint64_t texel, double (*out)[2]);

/* Rasterizes tile `tile` of a width-texel-wide map at the footprint's positions: samples gets
 * tile_w * tile_h * count entries (texel-major, as mb_raster_tile_points), offsets is scratch
 * of as many. Pure function of its inputs; safe to call concurrently for different tiles. */
void mb_footprint_tile(const mb_footprint *f, const mb_mesh *low, const mb_raster_bins *bins, int tile,
                       double (*offsets)[2], mb_texel_sample *samples, mb_raster_tile_stats *stats);

#endif
