/* footprint.c - the texel footprint's positions and their refinement (contract: footprint.h). */
#include "bake/footprint.h"

#include <math.h>

/* The footprint's key, mixed into the bake's seed so its scrambles are not the AO sampler's. */
#define FOOTPRINT_KEY 0x666f6f747072696eull

void mb_footprint_init(mb_footprint *f, uint64_t seed, uint32_t count, int refine)
{
    f->count = count ? count : 1;
    f->refined = refine && f->count < MB_FOOTPRINT_SAMPLES_REFINED ? MB_FOOTPRINT_SAMPLES_REFINED : f->count;
    mb_sampler_init(&f->sampler, MB_SAMPLER_SOBOL, mb_hash4(seed, FOOTPRINT_KEY, 0, 0));
}

void mb_footprint_offsets_range(const mb_footprint *f, uint64_t texel, uint32_t first, uint32_t n, double (*out)[2])
{
    enum { CHUNK = 64 };
    float p[CHUNK][2];
    for (uint32_t done = 0; done < n; done += CHUNK) {
        const uint32_t m = n - done < CHUNK ? n - done : CHUNK;
        /* Sobol ignores the count argument: the points are one progressive sequence. */
        mb_sampler_points(&f->sampler, texel, first + done, m, f->refined, p);
        for (uint32_t i = 0; i < m; ++i) /* 24-bit fixed point: exact in double */
            out[done + i][0] = p[i][0], out[done + i][1] = p[i][1];
    }
}

void mb_footprint_offsets(const mb_footprint *f, uint64_t texel, double (*out)[2])
{
    mb_footprint_offsets_range(f, texel, 0, f->count, out);
}

void mb_footprint_tile(const mb_footprint *f, const mb_mesh *low, const mb_raster_bins *bins, int tile,
                       double (*offsets)[2], mb_texel_sample *samples, mb_raster_tile_stats *stats)
{
    int x0, y0, w, h;
    mb_raster_tile_rect(bins, tile, &x0, &y0, &w, &h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            mb_footprint_offsets(f, (uint64_t)(y0 + y) * (uint64_t)bins->width + (uint64_t)(x0 + x),
                                 offsets + ((size_t)y * (size_t)w + (size_t)x) * f->count);
    mb_raster_tile_points(low, bins, tile, (int)f->count, (const double(*)[2])offsets, 1, samples, stats);
}

double mb_footprint_mean_length(const double sum[3], double norm2, uint32_t n, const double first[3], uint32_t n_first)
{
    if (n == 0)
        return 0.0;
    const double m2 = (sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]) / ((double)n * (double)n);
    const uint32_t n_second = n - n_first;
    if (n < 2)
        return sqrt(m2);
    /* the normals' own scatter over n - 1: the variance of the mean of independent positions */
    double correction = (norm2 / n - m2) / ((double)n - 1.0);
    if (n_first && n_second) {
        double d2 = 0;
        for (int c = 0; c < 3; ++c) {
            const double d = first[c] / n_first - (sum[c] - first[c]) / n_second;
            d2 += d * d;
        }
        const double halves = d2 * ((double)n_first * (double)n_second) / ((double)n * (double)n);
        correction = halves < correction ? halves : correction;
    }
    const double l2 = m2 - correction;
    return l2 > 0 ? sqrt(l2) : 0.0;
}

void mb_footprint_refined_texel(const mb_footprint *f, const mb_mesh *low, const mb_raster_bins *bins, int tile,
                                int x, int y, uint32_t total, double (*offsets)[2], mb_texel_sample *samples)
{
    const uint32_t extra = total - f->count;
    mb_footprint_offsets_range(f, (uint64_t)y * (uint64_t)bins->width + (uint64_t)x, f->count, extra, offsets);
    mb_raster_texel_points(low, bins, tile, x, y, (int)extra, (const double(*)[2])offsets, samples);
}
