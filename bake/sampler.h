/* sampler.h - where the AO rays of a texel go: 2-D points in [0, 1)^2 from one of three
 * samplers, and the mapping of those points onto the cosine-weighted hemisphere (internal to
 * bake/).
 *
 * Every point is a pure function of (seed, texel, sample index, sample count): no state
 * advances, so results do not depend on threads, tiles or the order texels are processed in.
 * A sampler is one function giving the 2-D point of sample i of texel t out of n.
 *
 * The samplers (the public enum mb_sampler_kind in maskbake.h names them):
 * - random: independent uniform points from a counter-based hash of (seed, texel, i).
 * - stratified: a jittered grid of cells over the square; sample i of n sits at a uniform
 *   position inside cell pi(i), where pi is a per-texel random bijection onto the cells.
 *   Rule for the grid of n samples: rows = the largest divisor of n not above sqrt(n); when
 *   n / rows <= 2 * rows the grid is exactly rows x (n / rows) and every cell holds one sample
 *   (all squares, all powers of two, 12, 24, 48, ...). Otherwise (primes and other long-thin
 *   factorisations) the grid is ceil(sqrt(n)) columns x ceil(n / columns) rows, at most
 *   2 ceil(sqrt(n)) - 1 cells more than n, and the n samples take n distinct cells chosen at
 *   random per texel. Each sample is uniform over the square either way, so the estimate is
 *   unbiased. The set is laid out for n as a whole: its prefixes are not stratified, so it
 *   suits fixed counts, not adaptive sampling.
 * - sobol: the first two dimensions of the Sobol sequence (a (0,2)-sequence in base 2: van der
 *   Corput and the Pascal-matrix dimension), each coordinate Owen-scrambled by a hash-based
 *   nested uniform scramble (Burley 2020, "Practical Hash-based Owen Scrambling") keyed by
 *   hash(seed, texel, dimension), so neighbouring texels have independent point sets and no
 *   pattern repeats across the map. Sample i is point i of the sequence, point 0 included.
 *   Any aligned block of 2^m points (indices b*2^m .. b*2^m + 2^m - 1) is a (0,m,2)-net: each
 *   of the 2^m elementary intervals [a/2^j, (a+1)/2^j) x [c/2^(m-j), (c+1)/2^(m-j)) holds
 *   exactly one point. Counts of 2^k get the full benefit; other counts use the first n points
 *   (unbiased, between the neighbouring powers of two in quality). The sequence is progressive:
 *   every prefix of length 2^k is a net, which adaptive sampling relies on.
 *
 * Supersampling: the rays of a texel form ONE point set of the texel's total ray count over all
 * its sub-positions; sub-position j traces the contiguous index range the bake assigns it
 * (bake.c: an even share in sub-position order). For sobol with 2^m rays per sub-position each
 * range is an aligned block, hence a (0,m,2)-net of its own, and the union over the K x K
 * sub-positions is a (0,k,2)-net of the texel's 2^k rays. The sub-position grid acts as the
 * third and fourth (stratified) dimensions: within every coarse stratum of directions the
 * blocks occupy different fine cells, permuted per stratum by the scramble, so position and
 * direction are jointly stratified and no sub-position is confined to a region of the
 * hemisphere. Stratified does the same at the level of cells (random cells per sub-position,
 * every cell of the texel's grid used once). Nothing is wasted: K x K supersampling with n rays
 * costs n rays and keeps the stratification of n.
 */
#ifndef MB_BAKE_SAMPLER_H
#define MB_BAKE_SAMPLER_H

#include "maskbake.h"

#include <math.h>

typedef struct mb_sampler mb_sampler;

/* The 2-D point in [0, 1)^2 of sample `index` of `count` samples of texel `texel`.
 * count lets the stratified sampler lay out the whole set (random and sobol ignore it). */
typedef void (*mb_sampler_point_fn)(const mb_sampler *s, uint64_t texel, uint32_t index,
                                    uint32_t count, float out[2]);

struct mb_sampler {
    mb_sampler_kind kind;  /* resolved: never MB_SAMPLER_DEFAULT */
    uint64_t seed;
    mb_sampler_point_fn point;
};

/* Sets up a sampler of that kind keyed by seed; MB_SAMPLER_DEFAULT resolves to the default
 * (mb_sampler_resolve). Unknown kinds resolve to the default too: validate first. */
void mb_sampler_init(mb_sampler *s, mb_sampler_kind kind, uint64_t seed);

/* 64 well-mixed bits from (seed, texel, sample, dimension): splitmix64's finaliser applied to
 * each key in turn, so neighbouring keys give unrelated outputs. */
uint64_t mb_hash4(uint64_t seed, uint64_t texel, uint32_t sample, uint32_t dimension);

/* A uniform float in [0, 1) (24 random bits) from the same key. */
static inline float mb_uniform(uint64_t seed, uint64_t texel, uint32_t sample, uint32_t dimension)
{
    return (float)(mb_hash4(seed, texel, sample, dimension) >> 40) * (1.0f / 16777216.0f);
}

/* Point `index` of the unscrambled Sobol (0,2)-sequence as 32-bit fixed point (value / 2^32):
 * out[0] the van der Corput radical inverse, out[1] the second Sobol dimension. */
void mb_sobol_2d(uint32_t index, uint32_t out[2]);

/* Nested uniform (Owen) scramble of a 32-bit fixed-point coordinate keyed by seed: digit k
 * (bit 31 - k) is flipped by a hash of seed and the k digits above it, so aligned intervals
 * map onto aligned intervals of the same size and nets stay nets. */
uint32_t mb_owen_scramble(uint32_t x, uint32_t seed);

/* The stratified sampler's grid for n samples (the rule above): columns x rows cells,
 * columns * rows >= n, equal to n when the grid is exact. */
void mb_stratified_grid(uint32_t n, uint32_t *columns, uint32_t *rows);

/* The cell (column + columns * row) sample `index` of `count` of texel `texel` sits in. */
uint32_t mb_stratified_cell(uint64_t seed, uint64_t texel, uint32_t index, uint32_t count);

/* Points [first, first + n) of `count` samples of texel `texel` into out[0..n): the same
 * points as n calls of s->point, for less (sobol hashes the texel's key once and makes eight
 * points at a time where the CPU has AVX2). */
void mb_sampler_points(const mb_sampler *s, uint64_t texel, uint32_t first, uint32_t n, uint32_t count,
                       float (*out)[2]);

/* sin and cos of t * pi/4 for t in [-1, 1]: Taylor series to t^9 and t^10 (truncation below
 * 2e-9, so float rounding, about 1e-7, is all the error). A libm sincosf call was a fifth of the
 * time of an AO ray's set-up, and a branch on the mapping's two halves is unpredictable. */
static inline void mb_sincos_quarter_pi(float t, float *sine, float *cosine)
{
    const float x = t * 0.785398163397448309616f, x2 = x * x;
    *sine = x * (1.0f + x2 * (-1.0f / 6 + x2 * (1.0f / 120 + x2 * (-1.0f / 5040 + x2 * (1.0f / 362880)))));
    *cosine = 1.0f + x2 * (-0.5f + x2 * (1.0f / 24 + x2 * (-1.0f / 720 + x2 * (1.0f / 40320 +
                                                                                  x2 * (-1.0f / 3628800)))));
}

/* Maps a point of [0, 1)^2 to a cosine-weighted direction on the +z hemisphere (Shirley-Chiu
 * concentric disk, then lifted: z = sqrt(1 - x^2 - y^2)), low distortion so stratification of
 * the square survives on the hemisphere. out is unit length with out[2] >= 0. Inline: it runs
 * once an AO ray. */
static inline void mb_cosine_hemisphere(const float p[2], float out[3])
{
    /* The larger of |a|, |b| is the radius r; the angle is pi/4 * (smaller / r) off the axis of
     * r: (x, y) = r (cos, sin) when |a| > |b|, else r (sin, cos) (phi = pi/2 - pi/4 * a/b).
     * Chosen with selects, not branches. */
    const float a = 2.0f * p[0] - 1.0f, b = 2.0f * p[1] - 1.0f;
    const int a_major = (a < 0 ? -a : a) > (b < 0 ? -b : b);
    const float r = a_major ? a : b, minor = a_major ? b : a;
    const float t = r != 0.0f ? minor / r : 0.0f;
    float sine, cosine;
    mb_sincos_quarter_pi(t, &sine, &cosine);
    const float x = r * (a_major ? cosine : sine), y = r * (a_major ? sine : cosine);
    const float z2 = 1.0f - x * x - y * y;
    out[0] = x;
    out[1] = y;
    out[2] = z2 > 0 ? sqrtf(z2) : 0.0f;
}

/* An orthonormal basis (t, b) completing unit n (Duff et al. 2017, branchless, no singularity). */
void mb_orthonormal_basis(const float n[3], float t[3], float b[3]);

#endif
