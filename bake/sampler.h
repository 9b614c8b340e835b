/* sampler.h - where the AO rays of a texel go: a counter-based random stream and the mapping of
 * 2-D points onto the cosine-weighted hemisphere (internal to bake/).
 *
 * Every number is a pure function of (seed, texel, sample index, dimension): no state advances,
 * so results do not depend on threads, tiles or the order texels are processed in. A sampler is
 * a small interface (one function giving the 2-D point of sample i of texel t out of n), so
 * stratified or Owen-scrambled Sobol samplers can be added without touching the AO pass.
 */
#ifndef MB_BAKE_SAMPLER_H
#define MB_BAKE_SAMPLER_H

#include "maskbake.h"

typedef enum mb_sampler_kind {
    MB_SAMPLER_RANDOM = 0  /* independent uniform points (counter-based hash) */
} mb_sampler_kind;

typedef struct mb_sampler mb_sampler;

/* The 2-D point in [0, 1)^2 of sample `index` of `count` samples of texel `texel`.
 * count lets stratified and low-discrepancy samplers lay out the whole set. */
typedef void (*mb_sampler_point_fn)(const mb_sampler *s, uint64_t texel, uint32_t index,
                                    uint32_t count, float out[2]);

struct mb_sampler {
    mb_sampler_kind kind;
    uint64_t seed;
    mb_sampler_point_fn point;
};

/* Sets up a sampler of that kind keyed by seed. */
void mb_sampler_init(mb_sampler *s, mb_sampler_kind kind, uint64_t seed);

/* 64 well-mixed bits from (seed, texel, sample, dimension): splitmix64's finaliser applied to
 * each key in turn, so neighbouring keys give unrelated outputs. */
uint64_t mb_hash4(uint64_t seed, uint64_t texel, uint32_t sample, uint32_t dimension);

/* A uniform float in [0, 1) (24 random bits) from the same key. */
static inline float mb_uniform(uint64_t seed, uint64_t texel, uint32_t sample, uint32_t dimension)
{
    return (float)(mb_hash4(seed, texel, sample, dimension) >> 40) * (1.0f / 16777216.0f);
}

/* Maps a point of [0, 1)^2 to a cosine-weighted direction on the +z hemisphere (Shirley-Chiu
 * concentric disk, then lifted: z = sqrt(1 - x^2 - y^2)), low distortion so stratification of
 * the square survives on the hemisphere. out is unit length with out[2] >= 0. */
void mb_cosine_hemisphere(const float p[2], float out[3]);

/* An orthonormal basis (t, b) completing unit n (Duff et al. 2017, branchless, no singularity). */
void mb_orthonormal_basis(const float n[3], float t[3], float b[3]);

#endif
