/* raster.h - UV-space rasterization of the low poly into texel samples (internal to bake/).
 *
 * Rules (documented in docs/formats.md, tested in tests/bake_raster.c):
 * - A sample position is inside a triangle by edge functions evaluated in double precision
 *   with the top-left rule, so a position on an edge shared by two triangles belongs to one.
 *   Winding is normalised per triangle, so mirrored UVs rasterize like unmirrored ones.
 * - Overlap: when several triangles contain a sample position, the lowest triangle index wins
 *   and the texel counts as overlapping.
 * - Conservative fallback: a texel whose centre no triangle contains, but which a triangle
 *   touches (slivers, tiny triangles), takes the nearest point of the lowest-index touching
 *   triangle, so slivers still get texels.
 * - Barycentrics are clamped to the triangle and renormalised, never extrapolated.
 * - Zero-area UV triangles emit no samples.
 * - UV tiles (mb_uv_wrap): triangle t belongs to the integer tile of its UV centroid
 *   (mb_raster_uv_tile). REPEAT rasterizes it shifted by that tile, CLIP unshifted; what then
 *   lies outside [0, 1] is clipped, and the triangle counts in clipped_triangles. A UDIM mode
 *   (one map per tile) is the same rule with a tile filter: bins_build keeps the triangles of
 *   the map's tile only, shifted by it, and bakes once per tile that holds any.
 */
#ifndef MB_BAKE_RASTER_H
#define MB_BAKE_RASTER_H

#include "maskbake.h"

#define MB_NO_TRIANGLE UINT32_MAX

/* One sample position inside a texel. */
typedef struct mb_texel_sample {
    uint32_t triangle;  /* low-poly triangle index, MB_NO_TRIANGLE when the position is uncovered */
    float bary[3];      /* barycentrics of corners 0, 1, 2; non-negative, sum 1 */
} mb_texel_sample;

/* Triangles binned by the tiles their UV bounds touch (CSR arrays), built once per bake. */
typedef struct mb_raster_bins {
    int width, height, tile_size;
    int tiles_x, tiles_y;
    mb_uv_wrap uv_wrap;
    uint64_t clipped_triangles; /* triangles with non-zero UV area partly or wholly outside
                                   [0, 1] after the wrap rule */
    uint32_t *offsets;   /* tiles_x * tiles_y + 1 */
    uint32_t *triangles; /* offsets[last] triangle indices, ascending within each tile */
} mb_raster_bins;

/* Bins every low-poly triangle with non-zero UV area by tile under the wrap rule uv_wrap;
 * low must have UVs. Tiles are numbered row-major: tile t covers x in [tx*ts, min(W, tx*ts+ts)),
 * likewise y. */
mb_result mb_raster_bins_build_wrap(const mb_mesh *low, int width, int height, int tile_size,
                                    mb_uv_wrap uv_wrap, mb_raster_bins *bins, mb_error *err);

/* mb_raster_bins_build_wrap with the default rule, MB_UV_WRAP_REPEAT. */
mb_result mb_raster_bins_build(const mb_mesh *low, int width, int height, int tile_size,
                               mb_raster_bins *bins, mb_error *err);

/* mb_raster_uv_tile and mb_raster_uv_overlap are public (maskbake.h). */
void mb_raster_bins_free(mb_raster_bins *bins);

typedef struct mb_raster_tile_stats {
    uint32_t covered_texels;  /* texels with at least one covered sample position */
    uint32_t overlap_texels;  /* texels with a sample position inside two or more triangles */
} mb_raster_tile_stats;

/* Rasterizes tile `tile` with K = supersample sub-positions per axis. samples receives
 * tile_w * tile_h * K * K entries, texel-major (row-major inside the tile), then sub-position
 * row-major: sub-position (a, b) of texel (x, y) has index s = b * K + a and sits at
 * ((x + (a + .5)/K)/W, (y + (b + .5)/K)/H). Uncovered positions have barycentrics (0, 0, 0).
 * Pure function of its inputs; safe to call concurrently for different tiles. */
void mb_raster_tile(const mb_mesh *low, const mb_raster_bins *bins, int tile, int supersample,
                    mb_texel_sample *samples, mb_raster_tile_stats *stats);

/* The largest K mb_raster_tile takes (larger values are clamped to it). */
#define MB_RASTER_MAX_K 16

/* Rasterizes tile `tile` at `count` positions per texel given as offsets inside the texel, in
 * [0, 1)^2: position j of texel (x, y) sits at ((x + offsets[j][0]) / W, (y + offsets[j][1]) / H),
 * or with per_texel at offsets[texel * count + j], texel the row-major index within the tile.
 * samples receives tile_w * tile_h * count entries, texel-major, position j last; the rules
 * above hold (top-left, lowest index wins, the conservative fallback at the same offsets).
 * mb_raster_tile is this at the K x K grid offsets, bit for bit. */
void mb_raster_tile_points(const mb_mesh *low, const mb_raster_bins *bins, int tile, int count,
                           const double (*offsets)[2], int per_texel, mb_texel_sample *samples,
                           mb_raster_tile_stats *stats);

/* mb_raster_tile_points for the one texel (x, y) of tile `tile` (map coordinates), at `count`
 * offsets inside it: samples gets count entries, exactly what the whole tile's call gives that
 * texel at those offsets. Pure function of its inputs. */
void mb_raster_texel_points(const mb_mesh *low, const mb_raster_bins *bins, int tile, int x, int y, int count,
                            const double (*offsets)[2], mb_texel_sample *samples);

/* Tile rectangle in texels. */
void mb_raster_tile_rect(const mb_raster_bins *bins, int tile, int *x0, int *y0, int *w, int *h);

#endif
