/* footprint.c - the texel footprint's positions (contract: footprint.h). */
#include "bake/footprint.h"

/* The footprint's key, mixed into the bake's seed so its scrambles are not the AO sampler's. */
#define FOOTPRINT_KEY 0x666f6f747072696eull

void mb_footprint_init(mb_footprint *f, uint64_t seed, uint32_t count)
{
    f->count = count ? count : 1;
    mb_sampler_init(&f->sampler, MB_SAMPLER_SOBOL, mb_hash4(seed, FOOTPRINT_KEY, 0, 0));
}

void mb_footprint_offsets(const mb_footprint *f, uint64_t texel, double (*out)[2])
{
    enum { CHUNK = 64 };
    float p[CHUNK][2];
    for (uint32_t first = 0; first < f->count; first += CHUNK) {
        const uint32_t n = f->count - first < CHUNK ? f->count - first : CHUNK;
        mb_sampler_points(&f->sampler, texel, first, n, f->count, p);
        for (uint32_t i = 0; i < n; ++i) /* 24-bit fixed point: exact in double */
            out[first + i][0] = p[i][0], out[first + i][1] = p[i][1];
    }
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
