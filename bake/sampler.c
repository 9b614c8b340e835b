/* sampler.c - the random, stratified and Owen-scrambled Sobol samplers, and the
 * cosine-weighted hemisphere mapping. */
#include "bake/sampler.h"

#include <math.h>
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define MB_SAMPLER_AVX2 1 /* 8 sobol points at a time where the CPU has AVX2 (checked at run time) */
#endif

/* Dimensions of mb_hash4 keys, so no two uses of one (seed, texel, sample) share bits. */
enum {
    DIM_RANDOM = 0,          /* random: both coordinates */
    DIM_STRATIFIED_JITTER,   /* stratified: position inside the cell */
    DIM_SOBOL_SCRAMBLE,      /* sobol: the per-texel scramble seeds (sample index unused) */
    DIM_STRATIFIED_CELLS     /* stratified: the per-texel cell bijection (sample index unused) */
};

static inline uint64_t mix64(uint64_t z)
{
    /* splitmix64 finaliser (Stafford's Mix13): full avalanche on 64 bits. */
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

uint64_t mb_hash4(uint64_t seed, uint64_t texel, uint32_t sample, uint32_t dimension)
{
    /* Each key goes through its own finaliser round, offset by distinct odd constants, so no
     * two keys can cancel (a plain xor of the keys would make (t, s) and (s, t) collide). */
    uint64_t h = mix64(seed + 0x9e3779b97f4a7c15ull);
    h = mix64(h ^ (texel + 0x632be59bd9b4e019ull));
    h = mix64(h ^ (((uint64_t)sample << 32 | dimension) + 0x8cb92ba72f3d8dd7ull));
    return h;
}

/* 24 bits of fixed point (value / 2^32) to a float in [0, 1): exact, never rounds up to 1. */
static inline float unit_float(uint32_t x) { return (float)(x >> 8) * (1.0f / 16777216.0f); }

/* ---------------------------------------------------------------- random */

static void random_point(const mb_sampler *s, uint64_t texel, uint32_t index, uint32_t count,
                         float out[2])
{
    (void)count;
    uint64_t h = mb_hash4(s->seed, texel, index, DIM_RANDOM);
    /* One hash gives both coordinates: 24 bits each from disjoint halves. */
    out[0] = (float)(h >> 40) * (1.0f / 16777216.0f);
    out[1] = (float)((h >> 8) & 0xffffffu) * (1.0f / 16777216.0f);
}

/* ---------------------------------------------------------------- stratified */

void mb_stratified_grid(uint32_t n, uint32_t *columns, uint32_t *rows)
{
    if (n <= 1) {
        *columns = *rows = 1;
        return;
    }
    uint32_t r = (uint32_t)sqrt((double)n);
    while ((uint64_t)(r + 1) * (r + 1) <= n) /* floor(sqrt(n)) exactly, whatever the rounding */
        ++r;
    while (r * r > n)
        --r;
    uint32_t d = r;
    while (n % d)
        --d;
    if (n / d <= 2 * d) {
        *rows = d;
        *columns = n / d;
        return;
    }
    uint32_t c = r * r == n ? r : r + 1; /* ceil(sqrt(n)) */
    *columns = c;
    *rows = (n + c - 1) / c;
}

/* A bijection of [0, 2^bits) keyed by k: rounds of xor with key bits, an odd multiply and an
 * xorshift, each invertible modulo 2^bits. */
static inline uint32_t keyed_bijection(uint32_t x, uint64_t k, uint32_t bits)
{
    const uint32_t mask = bits >= 32 ? 0xffffffffu : (1u << bits) - 1u;
    const uint32_t shift = bits / 2 + 1;
    for (int round = 0; round < 3; ++round) {
        x = (x ^ (uint32_t)(k >> (21 * round))) & mask;
        x = (x * (0x9e3779b1u | 1u) + (uint32_t)(k >> 40)) & mask;
        x ^= x >> shift;
        x = (x * 0x85ebca6bu) & mask;
        x ^= x >> (shift > 1 ? shift - 1 : 1);
    }
    return x & mask;
}

/* The cell of sample index on a columns x rows grid (see mb_stratified_cell). */
static uint32_t stratified_cell(uint64_t seed, uint64_t texel, uint32_t index, uint32_t cells)
{
    if (cells <= 1)
        return 0;
    uint32_t bits = 1;
    while (bits < 32 && (1u << bits) < cells)
        ++bits;
    const uint64_t k = mb_hash4(seed, texel, 0, DIM_STRATIFIED_CELLS);
    /* Cycle walking turns the bijection of [0, 2^bits) into one of [0, cells) (at most 2x the
     * domain, so under two steps on average); distinct indices < cells get distinct cells. */
    uint32_t c = index % cells;
    do
        c = keyed_bijection(c, k, bits);
    while (c >= cells);
    /* A random rotation makes every sample's cell exactly uniform over the grid whatever the
     * bijection's quality, so the estimate stays unbiased when cells > count. */
    uint64_t rotation = mix64(k ^ 0xd1b54a32d192ed03ull) % cells;
    return (uint32_t)(((uint64_t)c + rotation) % cells);
}

uint32_t mb_stratified_cell(uint64_t seed, uint64_t texel, uint32_t index, uint32_t count)
{
    uint32_t columns, rows;
    mb_stratified_grid(count, &columns, &rows);
    return stratified_cell(seed, texel, index, columns * rows);
}

static void stratified_point(const mb_sampler *s, uint64_t texel, uint32_t index, uint32_t count,
                             float out[2])
{
    uint32_t columns, rows;
    mb_stratified_grid(count, &columns, &rows);
    uint32_t cell = stratified_cell(s->seed, texel, index, columns * rows);
    uint64_t h = mb_hash4(s->seed, texel, index, DIM_STRATIFIED_JITTER);
    double jx = (double)(h >> 40) * (1.0 / 16777216.0), jy = (double)((h >> 8) & 0xffffffu) * (1.0 / 16777216.0);
    /* In double, then clamped below 1: (c + j) / n rounded to float could reach 1.0f. */
    float x = (float)(((double)(cell % columns) + jx) / columns);
    float y = (float)(((double)(cell / columns) + jy) / rows);
    out[0] = x < 1.0f ? x : 0x1.fffffep-1f;
    out[1] = y < 1.0f ? y : 0x1.fffffep-1f;
}

/* ---------------------------------------------------------------- sobol */

static inline uint32_t reverse_bits(uint32_t x)
{
    x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
    x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
    x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
    x = ((x >> 8) & 0x00ff00ffu) | ((x & 0x00ff00ffu) << 8);
    return (x >> 16) | (x << 16);
}

/* Dimension 1 of point index, bit-reversed (mb_sobol_2d says why it is these five steps). */
static inline uint32_t sobol_dimension_one_reversed(uint32_t index)
{
    uint32_t w = index;
    w ^= (w >> 1) & 0x55555555u;
    w ^= (w >> 2) & 0x33333333u;
    w ^= (w >> 4) & 0x0f0f0f0fu;
    w ^= (w >> 8) & 0x00ff00ffu;
    w ^= (w >> 16) & 0x0000ffffu;
    return w;
}

void mb_sobol_2d(uint32_t index, uint32_t out[2])
{
    /* Dimension 1's direction numbers are the rows of Pascal's triangle mod 2 (primitive
     * polynomial x + 1, m_1 = 1): v_(k+1) = 2^31, then v_(k+1) = v_k ^ (v_k >> 1), so bit 31 - r
     * of v_(k+1) is C(k, r) mod 2, which by Lucas's theorem is 1 exactly when r's bits are a
     * subset of k's. The point, the XOR of v_(k+1) over the index's set bits k, therefore has
     * bit 31 - r = the XOR of the index's bits at every superset k of r: five shift-and-mask
     * steps (the subset-sum transform over the 5-bit positions), not a loop over the index's
     * bits (tests/bake_sampler.c checks it against the direction numbers). */
    out[0] = reverse_bits(index);
    out[1] = reverse_bits(sobol_dimension_one_reversed(index));
}

/* A nested permutation of the bits of x, least significant first: each step changes bit k by a
 * function of bits below k only (adding carries upward; x * even depends on lower bits), so
 * applied to a bit-reversed coordinate it is an Owen scramble. The multipliers are Burley's
 * (2020), chosen there for good mixing of the Laine-Karras construction. */
static inline uint32_t nested_permute_low_first(uint32_t x, uint32_t seed)
{
    x += seed;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return x;
}

uint32_t mb_owen_scramble(uint32_t x, uint32_t seed)
{
    return reverse_bits(nested_permute_low_first(reverse_bits(x), seed));
}

/* Point index of a texel whose scramble key is k (sobol_point's body). */
static inline void sobol_keyed_point(uint64_t k, uint32_t index, float out[2])
{
    /* Both coordinates are bit-reversed values (dimension 0 is reverse_bits(index), dimension 1
     * reverse_bits(sobol_dimension_one_reversed(index))), so their Owen scrambles
     * (mb_owen_scramble: reverse, permute, reverse) need no reversal before the permutation. */
    uint32_t x = reverse_bits(nested_permute_low_first(index, (uint32_t)k));
    uint32_t y = reverse_bits(nested_permute_low_first(sobol_dimension_one_reversed(index), (uint32_t)(k >> 32)));
    out[0] = unit_float(x);
    out[1] = unit_float(y);
}

static void sobol_point(const mb_sampler *s, uint64_t texel, uint32_t index, uint32_t count,
                        float out[2])
{
    (void)count;
    /* One 64-bit hash of (seed, texel) keys both coordinates' scrambles; the sample index does
     * not enter it, so all of a texel's points share one scramble and stay a net. */
    sobol_keyed_point(mb_hash4(s->seed, texel, 0, DIM_SOBOL_SCRAMBLE), index, out);
}

#if MB_SAMPLER_AVX2
/* reverse_bits in eight lanes: the bits of each byte reversed, then the bytes (one shuffle). */
__attribute__((target("avx2"))) static inline __m256i reverse_bits8(__m256i x)
{
    const __m256i m1 = _mm256_set1_epi32(0x55555555), m2 = _mm256_set1_epi32(0x33333333),
                  m4 = _mm256_set1_epi32(0x0f0f0f0f);
    x = _mm256_or_si256(_mm256_and_si256(_mm256_srli_epi32(x, 1), m1), _mm256_slli_epi32(_mm256_and_si256(x, m1), 1));
    x = _mm256_or_si256(_mm256_and_si256(_mm256_srli_epi32(x, 2), m2), _mm256_slli_epi32(_mm256_and_si256(x, m2), 2));
    x = _mm256_or_si256(_mm256_and_si256(_mm256_srli_epi32(x, 4), m4), _mm256_slli_epi32(_mm256_and_si256(x, m4), 4));
    const __m256i bytes = _mm256_setr_epi8(3, 2, 1, 0, 7, 6, 5, 4, 11, 10, 9, 8, 15, 14, 13, 12, 3, 2, 1, 0, 7, 6, 5, 4,
                                           11, 10, 9, 8, 15, 14, 13, 12);
    return _mm256_shuffle_epi8(x, bytes);
}

__attribute__((target("avx2"))) static inline __m256i nested_permute_low_first8(__m256i x, uint32_t seed)
{
    x = _mm256_add_epi32(x, _mm256_set1_epi32((int)seed));
    x = _mm256_xor_si256(x, _mm256_mullo_epi32(x, _mm256_set1_epi32((int)0x6c50b47cu)));
    x = _mm256_xor_si256(x, _mm256_mullo_epi32(x, _mm256_set1_epi32((int)0xb82f1e52u)));
    x = _mm256_xor_si256(x, _mm256_mullo_epi32(x, _mm256_set1_epi32((int)0xc7afe638u)));
    x = _mm256_xor_si256(x, _mm256_mullo_epi32(x, _mm256_set1_epi32((int)0x8d22f6e6u)));
    return x;
}

/* sobol_keyed_point for indices first .. first + 7: the same integer steps in eight lanes, so
 * the same bits. */
__attribute__((target("avx2"))) static void sobol_keyed_points8(uint64_t k, uint32_t first, float (*out)[2])
{
    const __m256i index = _mm256_add_epi32(_mm256_set1_epi32((int)first), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
    __m256i w = index;
    w = _mm256_xor_si256(w, _mm256_and_si256(_mm256_srli_epi32(w, 1), _mm256_set1_epi32(0x55555555)));
    w = _mm256_xor_si256(w, _mm256_and_si256(_mm256_srli_epi32(w, 2), _mm256_set1_epi32(0x33333333)));
    w = _mm256_xor_si256(w, _mm256_and_si256(_mm256_srli_epi32(w, 4), _mm256_set1_epi32(0x0f0f0f0f)));
    w = _mm256_xor_si256(w, _mm256_and_si256(_mm256_srli_epi32(w, 8), _mm256_set1_epi32(0x00ff00ff)));
    w = _mm256_xor_si256(w, _mm256_and_si256(_mm256_srli_epi32(w, 16), _mm256_set1_epi32(0x0000ffff)));
    const __m256i x = reverse_bits8(nested_permute_low_first8(index, (uint32_t)k));
    const __m256i y = reverse_bits8(nested_permute_low_first8(w, (uint32_t)(k >> 32)));
    const __m256 scale = _mm256_set1_ps(1.0f / 16777216.0f); /* unit_float: 24 bits, exact */
    const __m256 fx = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_srli_epi32(x, 8)), scale);
    const __m256 fy = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_srli_epi32(y, 8)), scale);
    const __m256 lo = _mm256_unpacklo_ps(fx, fy), hi = _mm256_unpackhi_ps(fx, fy); /* x0 y0 x1 y1 | x4 y4 x5 y5 */
    _mm256_storeu_ps(out[0], _mm256_permute2f128_ps(lo, hi, 0x20));
    _mm256_storeu_ps(out[4], _mm256_permute2f128_ps(lo, hi, 0x31));
}
#endif

void mb_sampler_points(const mb_sampler *s, uint64_t texel, uint32_t first, uint32_t n, uint32_t count,
                       float (*out)[2])
{
    if (s->kind == MB_SAMPLER_SOBOL) { /* the texel's key hashed once, not once a point */
        const uint64_t k = mb_hash4(s->seed, texel, 0, DIM_SOBOL_SCRAMBLE);
        uint32_t i = 0;
#if MB_SAMPLER_AVX2
        if (n >= 8 && __builtin_cpu_supports("avx2"))
            for (; i + 8 <= n; i += 8)
                sobol_keyed_points8(k, first + i, out + i);
#endif
        for (; i < n; ++i)
            sobol_keyed_point(k, first + i, out[i]);
        return;
    }
    for (uint32_t i = 0; i < n; ++i)
        s->point(s, texel, first + i, count, out[i]);
}

/* ---------------------------------------------------------------- kinds */

const char *mb_sampler_name(mb_sampler_kind kind)
{
    static const char *const names[MB_SAMPLER_COUNT] = {"default", "random", "stratified", "sobol"};
    return (unsigned)kind < MB_SAMPLER_COUNT ? names[kind] : NULL;
}

mb_sampler_kind mb_sampler_resolve(mb_sampler_kind kind)
{
    /* sobol by measurement: the lowest RMSE of the three at every count from 16 to 4096 on every
     * fixture of bench_accuracy (NOTES-sampler.md has the tables). */
    return kind > MB_SAMPLER_DEFAULT && kind < MB_SAMPLER_COUNT ? kind : MB_SAMPLER_SOBOL;
}

void mb_sampler_init(mb_sampler *s, mb_sampler_kind kind, uint64_t seed)
{
    s->kind = mb_sampler_resolve(kind);
    s->seed = seed;
    switch (s->kind) {
    case MB_SAMPLER_STRATIFIED:
        s->point = stratified_point;
        break;
    case MB_SAMPLER_SOBOL:
        s->point = sobol_point;
        break;
    case MB_SAMPLER_RANDOM:
    default:
        s->point = random_point;
        break;
    }
}

/* ---------------------------------------------------------------- hemisphere */

void mb_orthonormal_basis(const float n[3], float t[3], float b[3])
{
    float sign = copysignf(1.0f, n[2]);
    float a = -1.0f / (sign + n[2]);
    float c = n[0] * n[1] * a;
    t[0] = 1.0f + sign * n[0] * n[0] * a;
    t[1] = sign * c;
    t[2] = -sign * n[0];
    b[0] = c;
    b[1] = sign + n[1] * n[1] * a;
    b[2] = -n[1];
}
