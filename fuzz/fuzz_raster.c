/* fuzz_raster.c - the UV rasterizer (bake/raster.c: mb_raster_bins_build + mb_raster_tile) on
 * a small low poly decoded from the input.
 *
 * Input: 5 header bytes, then UVs, 6 coordinates per triangle (corners u0 v0 u1 v1 u2 v2):
 *   byte 0: width - 1 (mod 48)       byte 1: height - 1 (mod 48)
 *   byte 2: first tile size - 1 (mod 64)   byte 4: second tile size - 1 (mod 64)
 *   byte 3: bits 0-1 supersample K - 1; bit 2 set: coordinates are raw little-endian floats
 *           (NaN, Inf, huge, subnormal), clear: 16-bit fixed point over [-0.25, 1.25], where
 *           shared corners and edges are common.
 * Checks, besides memory safety: every sample names a real triangle of non-zero UV area with
 * barycentrics that are finite, non-negative and sum to 1 (or is uncovered with zeros); bins
 * hold ascending valid indices; the tile statistics match the samples; and the output is the
 * same bits for both tile sizes (the determinism the bake promises for any --tile-size). */
#include "bake/raster.h"
#include "fuzz/fuzz_util.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Bounds that keep an execution near a millisecond at worst (a 1-texel tile size rasterizes
 * every triangle once per texel): longer inputs are ignored, so libFuzzer does not keep them. */
#define MAX_TRIANGLES 128
#define MAX_SIZE 48

typedef struct raster_input {
    int width, height, supersample, tile_size[2];
    mb_mesh low;
} raster_input;

/* Decodes data into in->low (uvs and triangle_count only: the rasterizer reads nothing else);
 * returns 0 when the input is shorter than a header or holds more than MAX_TRIANGLES. */
static int decode(const uint8_t *data, size_t size, raster_input *in)
{
    if (size < 5)
        return 0;
    in->width = 1 + data[0] % MAX_SIZE;
    in->height = 1 + data[1] % MAX_SIZE;
    in->tile_size[0] = 1 + data[2] % 64;
    in->tile_size[1] = 1 + data[4] % 64;
    in->supersample = 1 + (data[3] & 3);
    int raw = (data[3] >> 2) & 1;
    data += 5;
    size -= 5;
    size_t coord_bytes = raw ? 4 : 2;
    size_t n = size / (6 * coord_bytes);
    if (n > MAX_TRIANGLES)
        return 0;
    memset(&in->low, 0, sizeof in->low);
    in->low.triangle_count = n;
    in->low.uvs = malloc((6 * n + 1) * sizeof(float));
    if (!in->low.uvs)
        return 0;
    for (size_t i = 0; i < 6 * n; ++i, data += coord_bytes) {
        if (raw) {
            uint32_t bits = (uint32_t)data[0] | (uint32_t)data[1] << 8 | (uint32_t)data[2] << 16 |
                            (uint32_t)data[3] << 24;
            memcpy(&in->low.uvs[i], &bits, sizeof bits);
        } else {
            unsigned q = (unsigned)data[0] | (unsigned)data[1] << 8;
            in->low.uvs[i] = (float)(-0.25 + 1.5 * q / 65535.0);
        }
    }
    return 1;
}

/* Non-zero, finite UV area in pixel space: the triangles the rasterizer may emit. */
static int has_uv_area(const raster_input *in, uint32_t t)
{
    const float *uv = in->low.uvs + 6 * (size_t)t;
    double px[3], py[3];
    for (int c = 0; c < 3; ++c) {
        if (!isfinite(uv[2 * c]) || !isfinite(uv[2 * c + 1]))
            return 0;
        px[c] = (double)uv[2 * c] * in->width;
        py[c] = (double)uv[2 * c + 1] * in->height;
    }
    double area2 = (px[1] - px[0]) * (py[2] - py[0]) - (px[2] - px[0]) * (py[1] - py[0]);
    return area2 != 0.0 && isfinite(area2);
}

static void check_sample(const raster_input *in, const mb_texel_sample *s)
{
    if (s->triangle == MB_NO_TRIANGLE) {
        MB_FUZZ_REQUIRE(s->bary[0] == 0.0f && s->bary[1] == 0.0f && s->bary[2] == 0.0f,
                        "an uncovered sample with non-zero barycentrics");
        return;
    }
    MB_FUZZ_REQUIRE(s->triangle < in->low.triangle_count, "a sample names a triangle past the end");
    MB_FUZZ_REQUIRE(has_uv_area(in, s->triangle), "a sample names a zero-area or non-finite UV triangle");
    float sum = 0.0f;
    for (int k = 0; k < 3; ++k) {
        MB_FUZZ_REQUIRE(isfinite(s->bary[k]) && s->bary[k] >= 0.0f && !signbit(s->bary[k]),
                        "a barycentric that is negative, -0 or not finite");
        sum += s->bary[k];
    }
    MB_FUZZ_REQUIRE(fabsf(sum - 1.0f) < 1e-5f, "barycentrics that do not sum to 1");
}

/* Rasterizes the whole atlas with one tile size into image (width * height * K * K samples,
 * texel-major as in a tile); checks bins, samples and statistics; returns the totals. */
static void raster_all(const raster_input *in, int tile_size, mb_texel_sample *image,
                       mb_raster_tile_stats *total)
{
    mb_raster_bins bins;
    mb_error err = {{0}};
    mb_result r = mb_raster_bins_build(&in->low, in->width, in->height, tile_size, &bins, &err);
    MB_FUZZ_REQUIRE(r == MB_OK, "mb_raster_bins_build failed on a small valid atlas");
    const int KK = in->supersample * in->supersample;
    mb_texel_sample *tile_samples = malloc((size_t)tile_size * tile_size * KK * sizeof *tile_samples);
    MB_FUZZ_REQUIRE(tile_samples != NULL, "out of memory for a tile");
    total->covered_texels = total->overlap_texels = 0;
    for (int tile = 0; tile < bins.tiles_x * bins.tiles_y; ++tile) {
        for (uint32_t i = bins.offsets[tile]; i < bins.offsets[tile + 1]; ++i) {
            MB_FUZZ_REQUIRE(bins.triangles[i] < in->low.triangle_count, "a binned triangle past the end");
            MB_FUZZ_REQUIRE(i == bins.offsets[tile] || bins.triangles[i - 1] < bins.triangles[i],
                            "a tile's triangles are not strictly ascending");
        }
        int x0, y0, tw, th;
        mb_raster_tile_rect(&bins, tile, &x0, &y0, &tw, &th);
        MB_FUZZ_REQUIRE(tw >= 1 && th >= 1 && x0 + tw <= in->width && y0 + th <= in->height,
                        "a tile rectangle outside the atlas");
        mb_raster_tile_stats st = {0, 0};
        mb_raster_tile(&in->low, &bins, tile, in->supersample, tile_samples, &st);
        uint32_t covered = 0;
        for (int y = 0; y < th; ++y)
            for (int x = 0; x < tw; ++x) {
                const mb_texel_sample *ts = tile_samples + ((size_t)y * tw + x) * KK;
                int any = 0;
                for (int s = 0; s < KK; ++s) {
                    check_sample(in, &ts[s]);
                    any |= ts[s].triangle != MB_NO_TRIANGLE;
                }
                covered += (uint32_t)any;
                memcpy(image + ((size_t)(y0 + y) * in->width + (x0 + x)) * KK, ts, KK * sizeof *ts);
            }
        MB_FUZZ_REQUIRE(st.covered_texels == covered, "covered_texels differs from the samples");
        MB_FUZZ_REQUIRE(st.overlap_texels <= st.covered_texels, "more overlapping than covered texels");
        total->covered_texels += st.covered_texels;
        total->overlap_texels += st.overlap_texels;
    }
    free(tile_samples);
    mb_raster_bins_free(&bins);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    raster_input in;
    if (!decode(data, size, &in))
        return 0;
    const size_t n = (size_t)in.width * in.height * in.supersample * in.supersample;
    mb_texel_sample *image[2] = {calloc(n, sizeof(mb_texel_sample)), calloc(n, sizeof(mb_texel_sample))};
    MB_FUZZ_REQUIRE(image[0] && image[1], "out of memory for the atlas");
    mb_raster_tile_stats total[2];
    for (int i = 0; i < 2; ++i)
        raster_all(&in, in.tile_size[i], image[i], &total[i]);
    MB_FUZZ_REQUIRE(!memcmp(image[0], image[1], n * sizeof(mb_texel_sample)),
                    "the samples depend on the tile size");
    MB_FUZZ_REQUIRE(total[0].covered_texels == total[1].covered_texels &&
                        total[0].overlap_texels == total[1].overlap_texels,
                    "the statistics depend on the tile size");
    free(image[0]);
    free(image[1]);
    free(in.low.uvs);
    return 0;
}
