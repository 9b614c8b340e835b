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
    g->position = calloc(3 * n, sizeof *g->position);
    g->normal = calloc(3 * n, sizeof *g->normal);
    g->triangle = malloc(n * sizeof *g->triangle);
    if (!g->position || !g->normal || !g->triangle) {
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
    free(g->position);
    free(g->normal);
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
        g->position[3 * index + (size_t)c] = (float)(p[c] / count);
        g->normal[3 * index + (size_t)c] = len > 0 ? (float)(n[c] / len) : 0.0f;
    }
}

static double dist3(const float *a, const float *b)
{
    double d0 = (double)a[0] - b[0], d1 = (double)a[1] - b[1], d2 = (double)a[2] - b[2];
    return sqrt(d0 * d0 + d1 * d1 + d2 * d2);
}

/* The texel's size on the surface along x and y: the distance to its nearest valid neighbour of
 * the same island on each axis (the nearer of the two, so a step on one side does not inflate
 * it); 0 without one. */
static void texel_sizes(const mb_denoise_guides *g, const uint8_t *valid, float *size_xy, int threads)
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
                double d = dist3(g->position + 3 * i, g->position + 3 * j);
                if (d < best[off[k][2]])
                    best[off[k][2]] = d;
            }
            size_xy[2 * i] = isfinite(best[0]) ? (float)best[0] : 0.0f;
            size_xy[2 * i + 1] = isfinite(best[1]) ? (float)best[1] : 0.0f;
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

typedef struct level_in {
    const mb_denoise_guides *g;
    const uint8_t *valid;
    const float *size_xy;
    const mb_denoise_params *params;
    int count, step;
    float *const *from;  /* count planes */
    const float *var_from;
    float *const *to;
    float *var_to;
} level_in;

static void level_row(const level_in *L, int y)
{
    static const double h[5] = {1.0 / 16, 1.0 / 4, 3.0 / 8, 1.0 / 4, 1.0 / 16};
    const mb_denoise_guides *g = L->g;
    const int W = g->width, H = g->height;
    for (int x = 0; x < W; ++x) {
        const size_t i = (size_t)y * (size_t)W + (size_t)x;
        if (!L->valid[i]) {
            for (int c = 0; c < L->count; ++c)
                L->to[c][i] = L->from[c][i];
            L->var_to[i] = L->var_from[i];
            continue;
        }
        const float *pi = g->position + 3 * i, *ni = g->normal + 3 * i;
        const double ai = L->from[0][i], vi = L->var_from[i];
        const double sx = L->size_xy[2 * i], sy = L->size_xy[2 * i + 1];
        double sum_w = 0, sum_w2v = 0, sum_wa[8] = {0};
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
                double w = h[kx + 2] * h[ky + 2];
                if (j != i) {
                    const float *nj = g->normal + 3 * j;
                    double cosine = (double)ni[0] * nj[0] + (double)ni[1] * nj[1] + (double)ni[2] * nj[2];
                    if (cosine <= 0)
                        continue;
                    w *= power_of(cosine, L->params->normal_power);
                    double ex = kx * L->step * sx, ey = ky * L->step * sy;
                    double expected = sqrt(ex * ex + ey * ey);
                    double d = dist3(pi, g->position + 3 * j);
                    if (d > expected) {
                        double r = expected > 0 ? d / expected - 1.0 : INFINITY;
                        if (!(r < 8.0 * L->params->position_sigma))
                            continue;
                        w *= exp(-0.5 * r * r / (L->params->position_sigma * L->params->position_sigma));
                    }
                    double diff = fabs(ai - L->from[0][j]);
                    if (diff > 0) {
                        double sd = sqrt(vi + L->var_from[j]);
                        if (!(sd > 0))
                            continue;
                        w *= exp(-diff / (L->params->value_sigma * sd));
                    }
                }
                sum_w += w;
                sum_w2v += w * w * L->var_from[j];
                for (int c = 0; c < L->count; ++c)
                    sum_wa[c] += w * L->from[c][j];
            }
        }
        for (int c = 0; c < L->count; ++c)
            L->to[c][i] = (float)(sum_wa[c] / sum_w);
        L->var_to[i] = (float)(sum_w2v / (sum_w * sum_w));
    }
}

mb_result mb_denoise_run(float *const *planes, int count, const uint8_t *valid, const float *rays, int samples,
                         mb_denoise_guides *g, const mb_mesh *low, const mb_denoise_params *params, int threads,
                         mb_error *err)
{
    if (count < 1 || count > 8)
        return mb_error_set(err, MB_ERR_USAGE, "denoise: %d planes (1 to 8 are filtered at once)", count);
    mb_denoise_params defaults;
    if (!params) {
        mb_denoise_default_params(&defaults);
        params = &defaults;
    }
    const int W = g->width, H = g->height;
    const size_t n = (size_t)W * (size_t)H;
    uint32_t *island = malloc((low->triangle_count ? low->triangle_count : 1) * sizeof *island);
    float *size_xy = malloc(2 * n * sizeof *size_xy);
    float *var[2] = {malloc(n * sizeof(float)), malloc(n * sizeof(float))};
    float *spare[8] = {0};
    int ok = island && size_xy && var[0] && var[1];
    for (int c = 0; ok && c < count; ++c)
        ok = (spare[c] = malloc(n * sizeof(float))) != NULL;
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
    texel_sizes(g, valid, size_xy, threads);
    /* The binomial variance of each estimate, from the mean of its 3 x 3 neighbours of the same
     * island (its own value would tie the weight to its own noise: a dark outlier would admit
     * bright neighbours more readily than a bright one dark ones, and crevices would brighten),
     * with the prior of one half ray each way so that texels whose rays all agree still admit
     * the noise their count allows. */
#pragma omp parallel for schedule(static) num_threads(threads)
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const size_t i = (size_t)y * (size_t)W + (size_t)x;
            double N = rays ? rays[i] : samples, sum = 0;
            int k = 0;
            for (int yy = y - 1; valid[i] && yy <= y + 1; ++yy)
                for (int xx = x - 1; xx <= x + 1; ++xx) {
                    if (xx < 0 || yy < 0 || xx >= W || yy >= H)
                        continue;
                    const size_t j = (size_t)yy * (size_t)W + (size_t)xx;
                    if (valid[j] && g->triangle[j] == g->triangle[i])
                        sum += planes[0][j], k++;
                }
            double p = N > 0 && k ? (sum / k * N + 0.5) / (N + 1.0) : 0.5;
            var[0][i] = N > 0 ? (float)(p * (1.0 - p) / N) : 0.0f;
        }
    float *a[8], *b[8];
    for (int c = 0; c < count; ++c)
        a[c] = planes[c], b[c] = spare[c];
    int cur = 0;
    for (int it = 0; it < params->iterations; ++it) {
        level_in L = {g, valid, size_xy, params, count, 1 << it, a, var[cur], b, var[1 - cur]};
#pragma omp parallel for schedule(static) num_threads(threads)
        for (int y = 0; y < H; ++y)
            level_row(&L, y);
        for (int c = 0; c < count; ++c) {
            float *t = a[c];
            a[c] = b[c], b[c] = t;
        }
        cur = 1 - cur;
    }
    /* The result is in a[]: copy back where that is the spare buffer. */
    for (int c = 0; c < count; ++c)
        if (a[c] != planes[c])
            memcpy(planes[c], a[c], n * sizeof(float));
done:
    for (int c = 0; c < count; ++c)
        free(spare[c]);
    free(island);
    free(size_xy);
    free(var[0]);
    free(var[1]);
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
