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
 * the guides' terms computed once a tap and shared by the sets. */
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
            double w_guides = KERNEL[kx + 2] * KERNEL[ky + 2];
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
                    w_guides *= exp(-0.5 * r * r / position_scale);
                }
            }
            for (int k = 0; k < S; ++k) {
                const level_set *ls = &L->sets[k];
                double w = w_guides;
                if (!centre) {
                    double diff = fabs(ai[k] - ls->from[0][j]);
                    if (diff > 0) {
                        double sd = sqrt(vi[k] + ls->var_from[j]);
                        if (!(sd > 0))
                            continue;
                        w *= exp(-diff / (L->params->value_sigma * sd));
                    }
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

/* One row of one level. */
static void level_row(const level_in *L, int y)
{
    for (int x = 0; x < L->g->width; ++x)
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
            level_row(&L, y);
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
