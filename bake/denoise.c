/* denoise.c - the edge-avoiding a-trous filter of ray-estimated planes (denoise.h). */
#include "bake/denoise.h"

#include "mesh/uv_islands.h"

#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

void mb_denoise_default_params(mb_denoise_params *p)
{
    p->iterations = 3;
    p->normal_power = 32;
    p->position_sigma = 1.0;
    p->value_sigma = 1.0;
    p->portable = 0;
}

mb_result mb_denoise_guides_alloc(mb_denoise_guides *g, int width, int height, mb_error *err)
{
    const size_t n = (size_t)width * (size_t)height;
    memset(g, 0, sizeof *g);
    g->width = width;
    g->height = height;
    int ok = (g->triangle = malloc(n * sizeof *g->triangle)) != NULL;
    for (int c = 0; c < 3; ++c)
        ok &= (g->position[c] = calloc(n, sizeof(float))) && (g->normal[c] = calloc(n, sizeof(float)));
    if (!ok) {
        mb_denoise_guides_free(g);
        return mb_error_set(err, MB_ERR_NOMEM, "denoise: out of memory for the guides of %dx%d texels", width,
                            height);
    }
    for (size_t i = 0; i < n; ++i)
        g->triangle[i] = MB_NO_TRIANGLE;
    return MB_OK;
}

void mb_denoise_guides_free(mb_denoise_guides *g)
{
    for (int c = 0; c < 3; ++c) {
        free(g->position[c]);
        free(g->normal[c]);
    }
    free(g->triangle);
    memset(g, 0, sizeof *g);
}

void mb_denoise_guides_texel(mb_denoise_guides *g, size_t index, const mb_texel_sample *samples,
                             const mb_surface_hit *hits, const uint8_t *hit, uint32_t kk)
{
    double p[3] = {0, 0, 0}, n[3] = {0, 0, 0};
    uint32_t count = 0, first = MB_NO_TRIANGLE;
    for (uint32_t j = 0; j < kk; ++j) {
        if (samples[j].triangle == MB_NO_TRIANGLE)
            continue;
        if (first == MB_NO_TRIANGLE)
            first = samples[j].triangle;
        if (!hit || !hit[j])
            continue;
        for (int c = 0; c < 3; ++c) {
            p[c] += hits[j].position[c];
            n[c] += hits[j].shading_normal[c];
        }
        count++;
    }
    g->triangle[index] = first;
    if (!count)
        return;
    double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int c = 0; c < 3; ++c) {
        g->position[c][index] = (float)(p[c] / count);
        g->normal[c][index] = len > 0 ? (float)(n[c] / len) : 0.0f;
    }
}

/* The distance between the hit positions of texels i and j. */
static double dist3(const mb_denoise_guides *g, size_t i, size_t j)
{
    double d0 = (double)g->position[0][i] - g->position[0][j], d1 = (double)g->position[1][i] - g->position[1][j],
           d2 = (double)g->position[2][i] - g->position[2][j];
    return sqrt(d0 * d0 + d1 * d1 + d2 * d2);
}

/* The texel's size on the surface along x and y: the distance to its nearest valid neighbour of
 * the same island on each axis (the nearer of the two, so a step on one side does not inflate
 * it); 0 without one. */
static void texel_sizes(const mb_denoise_guides *g, const uint8_t *valid, float *size_x, float *size_y, int threads)
{
    const int W = g->width, H = g->height;
#pragma omp parallel for schedule(static) num_threads(threads)
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const size_t i = (size_t)y * (size_t)W + (size_t)x;
            double best[2] = {INFINITY, INFINITY};
            static const int off[4][3] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 1}, {0, 1, 1}};
            for (int k = 0; valid[i] && k < 4; ++k) {
                int xx = x + off[k][0], yy = y + off[k][1];
                if (xx < 0 || yy < 0 || xx >= W || yy >= H)
                    continue;
                const size_t j = (size_t)yy * (size_t)W + (size_t)xx;
                if (!valid[j] || g->triangle[j] != g->triangle[i])
                    continue;
                double d = dist3(g, i, j);
                if (d < best[off[k][2]])
                    best[off[k][2]] = d;
            }
            size_x[i] = isfinite(best[0]) ? (float)best[0] : 0.0f;
            size_y[i] = isfinite(best[1]) ? (float)best[1] : 0.0f;
        }
}

/* c^k for a whole k >= 0 by squaring: the filter's hot path, where pow() cost a third. */
static double power_of(double c, int k)
{
    double r = 1.0;
    for (; k; k >>= 1, c *= c)
        if (k & 1)
            r *= c;
    return r;
}

/* A tap whose exponent (position and value terms together) exceeds this is dropped: its weight,
 * below 4e-18 of the kernel's, moves no sum of doubles. */
#define EXP_CUT 40.0

/* exp(-x) for 0 <= x <= EXP_CUT: 2^n e^f with n = round(-x / ln 2) (rounded by the 1.5 * 2^52
 * trick, which also leaves n in the low bits), f = -x - n ln 2 in two parts (fdlibm's split, exact
 * for |n| < 2^20) and e^f by its Taylor series to f^12 in Horner form: within 2 ulp (4.5e-16) of
 * exp(-x). Plain IEEE operations in a fixed order, so the AVX2 path (exp_neg4) gives the same bits. */
static const double EXP_LOG2E = 1.4426950408889634, EXP_LN2_HI = 6.93147180369123816490e-01,
                    EXP_LN2_LO = 1.90821492927058770002e-10, EXP_ROUND = 6755399441055744.0 /* 1.5 * 2^52 */;
static const double EXP_TAYLOR[13] = {1.0,
                                      1.0,
                                      1.0 / 2,
                                      1.0 / 6,
                                      1.0 / 24,
                                      1.0 / 120,
                                      1.0 / 720,
                                      1.0 / 5040,
                                      1.0 / 40320,
                                      1.0 / 362880,
                                      1.0 / 3628800,
                                      1.0 / 39916800,
                                      1.0 / 479001600};

static double exp_neg(double x)
{
    const double y = -x, t = y * EXP_LOG2E + EXP_ROUND, n = t - EXP_ROUND;
    const double f = (y - n * EXP_LN2_HI) - n * EXP_LN2_LO;
    double p = EXP_TAYLOR[12];
    for (int k = 11; k >= 0; --k)
        p = p * f + EXP_TAYLOR[k];
    uint64_t tb, round_bits, scale_bits;
    double round = EXP_ROUND, scale;
    memcpy(&tb, &t, sizeof tb);
    memcpy(&round_bits, &round, sizeof round_bits);
    scale_bits = (tb - round_bits + 1023u) << 52;
    memcpy(&scale, &scale_bits, sizeof scale);
    return p * scale;
}

double mb_denoise_exp_neg(double x)
{
    return x > EXP_CUT ? 0.0 : exp_neg(x);
}

/* One set's planes at one level: read from `from`, written to `to`. */
typedef struct level_set {
    int count;
    float *from[8], *to[8];
    const float *var_from;
    float *var_to;
} level_set;

typedef struct level_in {
    const mb_denoise_guides *g;
    const uint8_t *valid;
    const float *size_x, *size_y;
    const mb_denoise_params *params;
    int step, set_count;
    level_set sets[MB_DENOISE_MAX_SETS];
} level_in;

static const double KERNEL[5] = {1.0 / 16, 1.0 / 4, 3.0 / 8, 1.0 / 4, 1.0 / 16};

/* Texel (x, y) of one level: its weighted mean over its 5 x 5 taps at the level's step, per set,
 * the guides' terms computed once a tap and shared by the sets. A tap's weight is the kernel's
 * times the normals' term times exp_neg(position exponent + the set's value exponent). */
static void level_texel(const level_in *L, int x, int y)
{
    const mb_denoise_guides *g = L->g;
    const int W = g->width, H = g->height, S = L->set_count;
    const size_t i = (size_t)y * (size_t)W + (size_t)x;
    if (!L->valid[i]) {
        for (int k = 0; k < S; ++k) {
            const level_set *ls = &L->sets[k];
            for (int c = 0; c < ls->count; ++c)
                ls->to[c][i] = ls->from[c][i];
            ls->var_to[i] = ls->var_from[i];
        }
        return;
    }
    const double sx = L->size_x[i], sy = L->size_y[i];
    const double position_sigma = L->params->position_sigma;
    const double position_scale = position_sigma * position_sigma;
    double ai[MB_DENOISE_MAX_SETS], vi[MB_DENOISE_MAX_SETS];
    double sum_w[MB_DENOISE_MAX_SETS] = {0}, sum_w2v[MB_DENOISE_MAX_SETS] = {0};
    double sum_wa[MB_DENOISE_MAX_SETS][8] = {{0}};
    for (int k = 0; k < S; ++k)
        ai[k] = L->sets[k].from[0][i], vi[k] = L->sets[k].var_from[i];
    for (int ky = -2; ky <= 2; ++ky) {
        const int yy = y + ky * L->step;
        if (yy < 0 || yy >= H)
            continue;
        for (int kx = -2; kx <= 2; ++kx) {
            const int xx = x + kx * L->step;
            if (xx < 0 || xx >= W)
                continue;
            const size_t j = (size_t)yy * (size_t)W + (size_t)xx;
            if (!L->valid[j] || g->triangle[j] != g->triangle[i])
                continue;
            const int centre = j == i;
            double w_guides = KERNEL[kx + 2] * KERNEL[ky + 2], position_exponent = 0.0;
            if (!centre) {
                double cosine = (double)g->normal[0][i] * g->normal[0][j] + (double)g->normal[1][i] * g->normal[1][j] +
                                (double)g->normal[2][i] * g->normal[2][j];
                if (!(cosine > 0))
                    continue;
                w_guides *= power_of(cosine, L->params->normal_power);
                double ex = kx * L->step * sx, ey = ky * L->step * sy;
                double expected = sqrt(ex * ex + ey * ey);
                double d = dist3(g, i, j);
                if (d > expected) {
                    double r = d / expected - 1.0; /* +inf where expected is 0 */
                    if (!(r < 8.0 * position_sigma))
                        continue;
                    position_exponent = 0.5 * r * r / position_scale;
                }
            }
            for (int k = 0; k < S; ++k) {
                const level_set *ls = &L->sets[k];
                double w = w_guides;
                if (!centre) {
                    double exponent = position_exponent, diff = fabs(ai[k] - ls->from[0][j]);
                    if (diff > 0) {
                        double sd = sqrt(vi[k] + ls->var_from[j]);
                        if (!(sd > 0))
                            continue;
                        exponent = exponent + diff / (L->params->value_sigma * sd);
                    }
                    if (!(exponent <= EXP_CUT))
                        continue;
                    w = w * exp_neg(exponent);
                }
                sum_w[k] += w;
                sum_w2v[k] += w * w * ls->var_from[j];
                for (int c = 0; c < ls->count; ++c)
                    sum_wa[k][c] += w * ls->from[c][j];
            }
        }
    }
    for (int k = 0; k < S; ++k) {
        const level_set *ls = &L->sets[k];
        for (int c = 0; c < ls->count; ++c)
            ls->to[c][i] = (float)(sum_wa[k][c] / sum_w[k]);
        ls->var_to[i] = (float)(sum_w2v[k] / (sum_w[k] * sum_w[k]));
    }
}

#if defined(__x86_64__)
#include <immintrin.h>

/* exp_neg of four lanes, the same operations in the same order (no FMA: target avx2 has none,
 * and the file is built without contraction). */
__attribute__((target("avx2"))) static inline __m256d exp_neg4(__m256d x)
{
    const __m256d round = _mm256_set1_pd(EXP_ROUND);
    const __m256d y = _mm256_sub_pd(_mm256_setzero_pd(), x);
    const __m256d t = _mm256_add_pd(_mm256_mul_pd(y, _mm256_set1_pd(EXP_LOG2E)), round);
    const __m256d n = _mm256_sub_pd(t, round);
    const __m256d f = _mm256_sub_pd(_mm256_sub_pd(y, _mm256_mul_pd(n, _mm256_set1_pd(EXP_LN2_HI))),
                                    _mm256_mul_pd(n, _mm256_set1_pd(EXP_LN2_LO)));
    __m256d p = _mm256_set1_pd(EXP_TAYLOR[12]);
    for (int k = 11; k >= 0; --k)
        p = _mm256_add_pd(_mm256_mul_pd(p, f), _mm256_set1_pd(EXP_TAYLOR[k]));
    __m256i bits = _mm256_sub_epi64(_mm256_castpd_si256(t), _mm256_castpd_si256(round));
    bits = _mm256_slli_epi64(_mm256_add_epi64(bits, _mm256_set1_epi64x(1023)), 52);
    return _mm256_mul_pd(p, _mm256_castsi256_pd(bits));
}

__attribute__((target("avx2"))) static inline __m256d load4(const float *p)
{
    return _mm256_cvtps_pd(_mm_loadu_ps(p));
}

/* Lanes of a 0/1 byte mask as all-ones doubles. */
__attribute__((target("avx2"))) static inline __m256d mask_of_bytes(const uint8_t *p)
{
    int32_t v;
    memcpy(&v, p, sizeof v);
    __m256i wide = _mm256_cvtepu8_epi64(_mm_cvtsi32_si128(v));
    return _mm256_castsi256_pd(_mm256_cmpgt_epi64(wide, _mm256_setzero_si256()));
}

/* Texels x .. x + 3 of row y as level_texel computes each (the same bits): every tap of the four
 * lies inside the row (x - 2 step >= 0, x + 3 + 2 step < W). A lane whose tap level_texel skips
 * adds a weight of +0, which leaves its sums as they were. */
__attribute__((target("avx2"))) static void level_block4(const level_in *L, int x, int y)
{
    const mb_denoise_guides *g = L->g;
    const int W = g->width, H = g->height, S = L->set_count;
    const size_t i = (size_t)y * (size_t)W + (size_t)x;
    const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
    const __m256d valid_i = mask_of_bytes(L->valid + i);
    const __m128i island_i = _mm_loadu_si128((const __m128i *)(const void *)(g->triangle + i));
    const __m256d sx = load4(L->size_x + i), sy = load4(L->size_y + i);
    const __m256d pix = load4(g->position[0] + i), piy = load4(g->position[1] + i), piz = load4(g->position[2] + i);
    const __m256d nix = load4(g->normal[0] + i), niy = load4(g->normal[1] + i), niz = load4(g->normal[2] + i);
    const double position_sigma = L->params->position_sigma;
    const __m256d position_limit = _mm256_set1_pd(8.0 * position_sigma);
    const __m256d position_scale = _mm256_set1_pd(position_sigma * position_sigma);
    const __m256d value_sigma = _mm256_set1_pd(L->params->value_sigma), cut = _mm256_set1_pd(EXP_CUT);
    const __m256d half = _mm256_set1_pd(0.5), sign = _mm256_set1_pd(-0.0);
    __m256d ai[MB_DENOISE_MAX_SETS], vi[MB_DENOISE_MAX_SETS];
    __m256d sum_w[MB_DENOISE_MAX_SETS], sum_w2v[MB_DENOISE_MAX_SETS], sum_wa[MB_DENOISE_MAX_SETS][8];
    for (int k = 0; k < S; ++k) {
        ai[k] = load4(L->sets[k].from[0] + i), vi[k] = load4(L->sets[k].var_from + i);
        sum_w[k] = sum_w2v[k] = zero;
        for (int c = 0; c < L->sets[k].count; ++c)
            sum_wa[k][c] = zero;
    }
    for (int ky = -2; ky <= 2; ++ky) {
        const int yy = y + ky * L->step;
        if (yy < 0 || yy >= H)
            continue;
        for (int kx = -2; kx <= 2; ++kx) {
            const size_t j = (size_t)yy * (size_t)W + (size_t)(x + kx * L->step);
            const int centre = kx == 0 && ky == 0;
            const __m128i island_j = _mm_loadu_si128((const __m128i *)(const void *)(g->triangle + j));
            __m256d keep = _mm256_and_pd(valid_i, mask_of_bytes(L->valid + j));
            keep = _mm256_and_pd(keep, _mm256_castsi256_pd(_mm256_cvtepi32_epi64(_mm_cmpeq_epi32(island_i, island_j))));
            if (_mm256_movemask_pd(keep) == 0)
                continue;
            __m256d w_guides = _mm256_set1_pd(KERNEL[kx + 2] * KERNEL[ky + 2]), position_exponent = zero;
            if (!centre) {
                __m256d cosine = _mm256_add_pd(
                    _mm256_add_pd(_mm256_mul_pd(nix, load4(g->normal[0] + j)), _mm256_mul_pd(niy, load4(g->normal[1] + j))),
                    _mm256_mul_pd(niz, load4(g->normal[2] + j)));
                keep = _mm256_and_pd(keep, _mm256_cmp_pd(cosine, zero, _CMP_GT_OQ));
                __m256d power = one, c = cosine;
                for (int k = L->params->normal_power; k; k >>= 1, c = _mm256_mul_pd(c, c))
                    if (k & 1)
                        power = _mm256_mul_pd(power, c);
                w_guides = _mm256_mul_pd(w_guides, power);
                const __m256d ex = _mm256_mul_pd(_mm256_set1_pd((double)(kx * L->step)), sx);
                const __m256d ey = _mm256_mul_pd(_mm256_set1_pd((double)(ky * L->step)), sy);
                const __m256d expected = _mm256_sqrt_pd(_mm256_add_pd(_mm256_mul_pd(ex, ex), _mm256_mul_pd(ey, ey)));
                const __m256d dx = _mm256_sub_pd(pix, load4(g->position[0] + j));
                const __m256d dy = _mm256_sub_pd(piy, load4(g->position[1] + j));
                const __m256d dz = _mm256_sub_pd(piz, load4(g->position[2] + j));
                const __m256d d = _mm256_sqrt_pd(
                    _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)), _mm256_mul_pd(dz, dz)));
                const __m256d far = _mm256_and_pd(keep, _mm256_cmp_pd(d, expected, _CMP_GT_OQ));
                if (_mm256_movemask_pd(far)) {
                    const __m256d r = _mm256_sub_pd(_mm256_div_pd(d, expected), one);
                    /* keep unless far and !(r < limit) */
                    keep = _mm256_andnot_pd(_mm256_andnot_pd(_mm256_cmp_pd(r, position_limit, _CMP_LT_OQ), far), keep);
                    position_exponent = _mm256_and_pd(
                        far, _mm256_div_pd(_mm256_mul_pd(_mm256_mul_pd(half, r), r), position_scale));
                    if (_mm256_movemask_pd(keep) == 0)
                        continue;
                }
            }
            for (int k = 0; k < S; ++k) {
                const level_set *ls = &L->sets[k];
                const __m256d vj = load4(ls->var_from + j);
                __m256d w = _mm256_and_pd(w_guides, keep);
                if (!centre) {
                    const __m256d diff = _mm256_andnot_pd(sign, _mm256_sub_pd(ai[k], load4(ls->from[0] + j)));
                    const __m256d sd = _mm256_sqrt_pd(_mm256_add_pd(vi[k], vj));
                    const __m256d differs = _mm256_cmp_pd(diff, zero, _CMP_GT_OQ);
                    __m256d keep_k = _mm256_andnot_pd(_mm256_andnot_pd(_mm256_cmp_pd(sd, zero, _CMP_GT_OQ), differs), keep);
                    const __m256d value_exponent = _mm256_div_pd(diff, _mm256_mul_pd(value_sigma, sd));
                    const __m256d exponent =
                        _mm256_blendv_pd(position_exponent, _mm256_add_pd(position_exponent, value_exponent), differs);
                    keep_k = _mm256_and_pd(keep_k, _mm256_cmp_pd(exponent, cut, _CMP_LE_OQ));
                    if (_mm256_movemask_pd(keep_k) == 0)
                        continue;
                    /* exp_neg of a dropped lane's exponent (maybe inf or NaN) is masked away. */
                    const __m256d safe = _mm256_and_pd(exponent, keep_k);
                    w = _mm256_and_pd(_mm256_mul_pd(w_guides, exp_neg4(safe)), keep_k);
                }
                sum_w[k] = _mm256_add_pd(sum_w[k], w);
                sum_w2v[k] = _mm256_add_pd(sum_w2v[k], _mm256_mul_pd(_mm256_mul_pd(w, w), vj));
                for (int c = 0; c < ls->count; ++c)
                    sum_wa[k][c] = _mm256_add_pd(sum_wa[k][c], _mm256_mul_pd(w, load4(ls->from[c] + j)));
            }
        }
    }
    for (int k = 0; k < S; ++k) {
        const level_set *ls = &L->sets[k];
        float out[4];
        for (int c = 0; c < ls->count; ++c) {
            _mm_storeu_ps(out, _mm256_cvtpd_ps(_mm256_div_pd(sum_wa[k][c], sum_w[k])));
            for (int l = 0; l < 4; ++l)
                ls->to[c][i + (size_t)l] = L->valid[i + (size_t)l] ? out[l] : ls->from[c][i + (size_t)l];
        }
        _mm_storeu_ps(out, _mm256_cvtpd_ps(_mm256_div_pd(sum_w2v[k], _mm256_mul_pd(sum_w[k], sum_w[k]))));
        for (int l = 0; l < 4; ++l)
            ls->var_to[i + (size_t)l] = L->valid[i + (size_t)l] ? out[l] : ls->var_from[i + (size_t)l];
    }
}
#endif

/* One row of one level: blocks of four texels whose taps all lie inside the row on the AVX2 path
 * where the CPU has it and params->portable is 0, every other texel by level_texel (the same
 * bits either way). */
static void level_row(const level_in *L, int y, int vector)
{
    const int W = L->g->width, reach = 2 * L->step;
    int x = 0;
#if defined(__x86_64__)
    if (vector) {
        for (; x < reach && x < W; ++x)
            level_texel(L, x, y);
        for (; x + 3 + reach < W; x += 4)
            level_block4(L, x, y);
    }
#else
    (void)vector;
#endif
    for (; x < W; ++x)
        level_texel(L, x, y);
}

/* The starting variance of set's planes[0] at every texel into var, pooled over the texel's
 * 3 x 3 valid neighbours of its island (its own alone would tie the weight to its own noise: a
 * dark outlier would admit bright neighbours more readily than a bright one dark ones, and
 * crevices would brighten). With a variance plane, the neighbours' mean variance; without one
 * (AO), the binomial variance of the neighbours' mean value over the texel's ray count, with the
 * prior of one half ray each way so that texels whose rays all agree still admit the noise
 * their count allows. */
static void pooled_variance(const mb_denoise_set *set, const uint8_t *valid, const float *rays, int samples,
                            const mb_denoise_guides *g, float *var, int threads)
{
    const int W = g->width, H = g->height;
#pragma omp parallel for schedule(static) num_threads(threads)
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const size_t i = (size_t)y * (size_t)W + (size_t)x;
            double sum = 0;
            int k = 0;
            for (int yy = y - 1; valid[i] && yy <= y + 1; ++yy)
                for (int xx = x - 1; xx <= x + 1; ++xx) {
                    if (xx < 0 || yy < 0 || xx >= W || yy >= H)
                        continue;
                    const size_t j = (size_t)yy * (size_t)W + (size_t)xx;
                    if (valid[j] && g->triangle[j] == g->triangle[i])
                        sum += set->variance ? set->variance[j] : set->planes[0][j], k++;
                }
            if (set->variance) {
                var[i] = k ? (float)(sum / k) : 0.0f;
                continue;
            }
            double N = rays ? rays[i] : samples;
            double p = N > 0 && k ? (sum / k * N + 0.5) / (N + 1.0) : 0.5;
            var[i] = N > 0 ? (float)(p * (1.0 - p) / N) : 0.0f;
        }
}

mb_result mb_denoise_run(const mb_denoise_set *sets, int set_count, const uint8_t *valid, const float *rays,
                         int samples, mb_denoise_guides *g, const mb_mesh *low, const mb_denoise_params *params,
                         int threads, mb_error *err)
{
    if (set_count < 1 || set_count > MB_DENOISE_MAX_SETS)
        return mb_error_set(err, MB_ERR_USAGE, "denoise: %d sets (1 to %d are filtered at once)", set_count,
                            MB_DENOISE_MAX_SETS);
    for (int k = 0; k < set_count; ++k)
        if (sets[k].count < 1 || sets[k].count > 8)
            return mb_error_set(err, MB_ERR_USAGE, "denoise: %d planes in a set (1 to 8 are filtered at once)",
                                sets[k].count);
    mb_denoise_params defaults;
    if (!params) {
        mb_denoise_default_params(&defaults);
        params = &defaults;
    }
    const int W = g->width, H = g->height;
    const size_t n = (size_t)W * (size_t)H;
    uint32_t *island = malloc((low->triangle_count ? low->triangle_count : 1) * sizeof *island);
    float *size_x = malloc(n * sizeof *size_x), *size_y = malloc(n * sizeof *size_y);
    float *var[MB_DENOISE_MAX_SETS][2] = {{0}};
    float *spare[MB_DENOISE_MAX_SETS][8] = {{0}};
    int ok = island && size_x && size_y;
    for (int k = 0; ok && k < set_count; ++k) {
        ok = (var[k][0] = malloc(n * sizeof(float))) && (var[k][1] = malloc(n * sizeof(float)));
        for (int c = 0; ok && c < sets[k].count; ++c)
            ok = (spare[k][c] = malloc(n * sizeof(float))) != NULL;
    }
    mb_result r = MB_OK;
    if (!ok) {
        r = mb_error_set(err, MB_ERR_NOMEM, "denoise: out of memory for %dx%d texels", W, H);
        goto done;
    }
    if ((r = mb_mesh_uv_islands(low, island, NULL, err)) != MB_OK)
        goto done;
    for (size_t i = 0; i < n; ++i)
        if (g->triangle[i] != MB_NO_TRIANGLE)
            g->triangle[i] = island[g->triangle[i]];
    texel_sizes(g, valid, size_x, size_y, threads);
    for (int k = 0; k < set_count; ++k)
        pooled_variance(&sets[k], valid, rays, samples, g, var[k][0], threads);
    float *a[MB_DENOISE_MAX_SETS][8], *b[MB_DENOISE_MAX_SETS][8];
    for (int k = 0; k < set_count; ++k)
        for (int c = 0; c < sets[k].count; ++c)
            a[k][c] = sets[k].planes[c], b[k][c] = spare[k][c];
#if defined(__x86_64__)
    const int vector = !params->portable && __builtin_cpu_supports("avx2");
#else
    const int vector = 0;
#endif
    int cur = 0;
    for (int it = 0; it < params->iterations; ++it) {
        level_in L = {g, valid, size_x, size_y, params, 1 << it, set_count, {{0}}};
        for (int k = 0; k < set_count; ++k) {
            level_set *ls = &L.sets[k];
            ls->count = sets[k].count;
            memcpy(ls->from, a[k], sizeof ls->from);
            memcpy(ls->to, b[k], sizeof ls->to);
            ls->var_from = var[k][cur];
            ls->var_to = var[k][1 - cur];
        }
#pragma omp parallel for schedule(static) num_threads(threads)
        for (int y = 0; y < H; ++y)
            level_row(&L, y, vector);
        for (int k = 0; k < set_count; ++k)
            for (int c = 0; c < sets[k].count; ++c) {
                float *t = a[k][c];
                a[k][c] = b[k][c], b[k][c] = t;
            }
        cur = 1 - cur;
    }
    /* The result is in a[]: copy back where that is the spare buffer. */
    for (int k = 0; k < set_count; ++k)
        for (int c = 0; c < sets[k].count; ++c)
            if (a[k][c] != sets[k].planes[c])
                memcpy(sets[k].planes[c], a[k][c], n * sizeof(float));
done:
    for (int k = 0; k < MB_DENOISE_MAX_SETS; ++k) {
        for (int c = 0; c < 8; ++c)
            free(spare[k][c]);
        free(var[k][0]);
        free(var[k][1]);
    }
    free(island);
    free(size_x);
    free(size_y);
    return r;
}

void mb_denoise_renormalize(float *const xyz[3], const uint8_t *valid, size_t texels)
{
    for (size_t i = 0; i < texels; ++i) {
        if (!valid[i])
            continue;
        double v[3], len2 = 0;
        for (int c = 0; c < 3; ++c) {
            v[c] = 2.0 * (double)xyz[c][i] - 1.0;
            len2 += v[c] * v[c];
        }
        if (len2 > 0)
            for (int c = 0; c < 3; ++c)
                xyz[c][i] = (float)(v[c] / sqrt(len2) * 0.5 + 0.5);
    }
}
