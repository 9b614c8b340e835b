/* raster.c - UV-space rasterization of the low poly into texel samples (contract: raster.h).
 *
 * Conventions (docs/formats.md's "UV rasterization" states the same):
 * - Pixel space is ((u - tu) * W, (v - tv) * H); UVs already follow glTF (v down, row 0 at
 *   the top). (tu, tv) is the triangle's UV tile under REPEAT and (0, 0) under CLIP.
 *   Texel (i, j) covers [i, i+1) x [j, j+1); what lies outside the image is clipped.
 * - Edge functions are evaluated in double precision. Each edge is evaluated with its endpoints
 *   in a canonical (lexicographic) order and the sign applied afterwards, so the two triangles
 *   sharing an edge compute bit-identical magnitudes of opposite sign: a position is never
 *   owned by both, and never by neither.
 * - Winding is normalised so the edge functions E are positive inside. A position with E == 0
 *   belongs to the triangle when the edge is "top-left": its inward normal (A, B) = grad E has
 *   A > 0 (the triangle lies to the right: a left edge), or A == 0 and B > 0 (a horizontal edge
 *   with the triangle below it, y pointing down: a top edge).
 * - Sample s of a texel is sub-position (a, b) = (s % K, s / K): s = b * K + a, row-major.
 *   Uncovered samples keep bary (0, 0, 0). Texels filled by the conservative fallback count as
 *   covered but never as overlapping. Triangles with non-finite UVs are skipped like zero-area
 *   ones (mb_mesh_load rejects them; this only keeps hand-built meshes from crashing).
 * - Barycentrics are float: interpolating absolute coordinates with them is exact to about
 *   6e-8 of the coordinates' magnitude (1e-4 texel at u = 1 of a 2048 atlas).
 */
#include "bake/raster.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* One edge of a triangle in pixel space, canonical endpoint first. */
typedef struct mb_edge {
    double ax, ay;  /* canonical start point */
    double dx, dy;  /* canonical end - start */
    double sign;    /* +1 or -1: makes E positive inside the triangle */
    int top_left;   /* positions with E == 0 are inside */
} mb_edge;

/* A triangle prepared for rasterization: edge k is opposite corner k, so E_k / sum E is
 * barycentric k. */
typedef struct mb_raster_tri {
    double px[3], py[3];
    double min_x, max_x, min_y, max_y;
    mb_edge edge[3];
} mb_raster_tri;

/* E of edge e at (x, y) split into the row term (a function of y) and the column term, so a
 * row can reuse its term; the split changes no bits. */
static inline double mb_edge_row_term(const mb_edge *e, double y) { return e->dx * (y - e->ay); }
static inline double mb_edge_col_term(const mb_edge *e, double x) { return e->dy * (x - e->ax); }

static inline int mb_edge_inside(const mb_edge *e, double E)
{
    return E > 0.0 || (E == 0.0 && e->top_left);
}

void mb_raster_uv_tile(const float uv[6], double tile[2])
{
    for (int k = 0; k < 2; ++k)
        tile[k] = floor(((double)uv[k] + (double)uv[2 + k] + (double)uv[4 + k]) / 3.0);
}

/* Sets up the pixel-space triangle t of low under the wrap rule; returns 0 for zero UV area
 * (or non-finite UVs). */
static int mb_raster_tri_setup(const mb_mesh *low, size_t t, int width, int height, mb_uv_wrap wrap,
                               mb_raster_tri *tri)
{
    const float *uv = low->uvs + 6 * t;
    for (int c = 0; c < 6; ++c)
        if (!isfinite(uv[c]))
            return 0;
    double tile[2] = {0.0, 0.0};
    if (wrap == MB_UV_WRAP_REPEAT)
        mb_raster_uv_tile(uv, tile);
    for (int c = 0; c < 3; ++c) {
        /* The same (uv, tile) always gives the same bits, so the shared corners of two triangles
         * of one tile land on identical pixel coordinates (exactly, for tile (0, 0): a 24-bit
         * mantissa times a size below 2^29). */
        tri->px[c] = ((double)uv[2 * c] - tile[0]) * width;
        tri->py[c] = ((double)uv[2 * c + 1] - tile[1]) * height;
    }
    double area2 = (tri->px[1] - tri->px[0]) * (tri->py[2] - tri->py[0])
                 - (tri->px[2] - tri->px[0]) * (tri->py[1] - tri->py[0]);
    if (!(area2 != 0.0) || !isfinite(area2))
        return 0;
    double orient = area2 > 0.0 ? 1.0 : -1.0;
    for (int k = 0; k < 3; ++k) {
        int a = (k + 1) % 3, b = (k + 2) % 3;
        double s = orient;
        /* For area2 > 0 the edge a -> b has the triangle on its positive side; reversing the
         * edge into canonical order flips that. */
        if (tri->px[b] < tri->px[a] || (tri->px[b] == tri->px[a] && tri->py[b] < tri->py[a])) {
            int tmp = a; a = b; b = tmp;
            s = -s;
        }
        mb_edge *e = &tri->edge[k];
        e->ax = tri->px[a];
        e->ay = tri->py[a];
        e->dx = tri->px[b] - tri->px[a];
        e->dy = tri->py[b] - tri->py[a];
        e->sign = s;
        /* E = s * (dx * (y - ay) - dy * (x - ax)), so grad E = s * (-dy, dx). */
        double A = -s * e->dy, B = s * e->dx;
        e->top_left = A > 0.0 || (A == 0.0 && B > 0.0);
    }
    tri->min_x = fmin(tri->px[0], fmin(tri->px[1], tri->px[2]));
    tri->max_x = fmax(tri->px[0], fmax(tri->px[1], tri->px[2]));
    tri->min_y = fmin(tri->py[0], fmin(tri->py[1], tri->py[2]));
    tri->max_y = fmax(tri->py[0], fmax(tri->py[1], tri->py[2]));
    return 1;
}

/* Texel range [*i0, *i1] (inclusive) whose open interval (i, i+1) meets [lo, hi], clipped to
 * [0, n - 1]; returns 0 when empty. Every sample position and every touched texel of the
 * triangle lies in this range. */
static int mb_texel_range(double lo, double hi, int n, int *i0, int *i1)
{
    if (!(hi > 0.0) || !(lo < (double)n))
        return 0;
    double f0 = floor(lo), f1 = ceil(hi) - 1.0;
    *i0 = f0 < 0.0 ? 0 : (int)f0;
    *i1 = f1 > (double)(n - 1) ? n - 1 : (int)f1;
    return *i0 <= *i1;
}

/* The texel range [*x0, *x1] x [*y0, *y1] of a set-up triangle in a width x height atlas;
 * returns 0 when it touches no texel. */
static int mb_tri_texel_range(const mb_raster_tri *tri, int width, int height, int *x0, int *x1,
                              int *y0, int *y1)
{
    return mb_texel_range(tri->min_x, tri->max_x, width, x0, x1) &&
           mb_texel_range(tri->min_y, tri->max_y, height, y0, y1);
}

/* Does a set-up triangle reach outside the image (so part or all of it is clipped)? */
static int mb_tri_clipped(const mb_raster_tri *tri, int width, int height)
{
    return tri->min_x < 0.0 || tri->min_y < 0.0 || tri->max_x > (double)width ||
           tri->max_y > (double)height;
}

/* Writes barycentrics from three non-negative weights (not all zero), normalised in double and
 * rounded once to float: a second normalisation in float would only add rounding error.
 * +0.0 for zero keeps the sign bit free (the overlap flag below uses it). */
static void mb_store_bary(mb_texel_sample *s, uint32_t t, const double w[3])
{
    double sum = w[0] + w[1] + w[2];
    s->triangle = t;
    for (int k = 0; k < 3; ++k) {
        float b = (float)(w[k] / sum);
        s->bary[k] = b > 0.0f ? b : 0.0f;
    }
}

/* Barycentrics of the point of tri closest to (x, y): the position itself when inside,
 * otherwise its projection onto the nearest edge segment (never an extrapolation). */
static void mb_closest_bary(const mb_raster_tri *tri, double x, double y, double out[3])
{
    double E[3];
    int inside = 1;
    for (int k = 0; k < 3; ++k) {
        const mb_edge *e = &tri->edge[k];
        E[k] = e->sign * (mb_edge_row_term(e, y) - mb_edge_col_term(e, x));
        inside &= E[k] >= 0.0;
    }
    double sum = E[0] + E[1] + E[2];
    if (inside && sum > 0.0) {
        for (int k = 0; k < 3; ++k)
            out[k] = E[k] / sum;
        return;
    }
    double best = INFINITY;
    for (int k = 0; k < 3; ++k) {
        int a = (k + 1) % 3, b = (k + 2) % 3;
        double dx = tri->px[b] - tri->px[a], dy = tri->py[b] - tri->py[a];
        double len2 = dx * dx + dy * dy;
        double t = len2 > 0.0 ? ((x - tri->px[a]) * dx + (y - tri->py[a]) * dy) / len2 : 0.0;
        t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
        double qx = tri->px[a] + t * dx - x, qy = tri->py[a] + t * dy - y;
        double d2 = qx * qx + qy * qy;
        if (d2 < best) {
            best = d2;
            out[k] = 0.0;
            out[a] = 1.0 - t;
            out[b] = t;
        }
    }
}

/* Conservative test: does tri meet the open square (x, x+1) x (y, y+1)? Bounding boxes overlap
 * and no edge has the whole square outside (E at the centre plus the half-extent bound). */
static int mb_tri_touches_texel(const mb_raster_tri *tri, int x, int y)
{
    if (!(tri->min_x < x + 1.0 && tri->max_x > x && tri->min_y < y + 1.0 && tri->max_y > y))
        return 0;
    double cx = x + 0.5, cy = y + 0.5;
    for (int k = 0; k < 3; ++k) {
        const mb_edge *e = &tri->edge[k];
        double E = e->sign * (mb_edge_row_term(e, cy) - mb_edge_col_term(e, cx));
        if (!(E + 0.5 * (fabs(e->dx) + fabs(e->dy)) > 0.0))
            return 0;
    }
    return 1;
}

mb_result mb_raster_bins_build(const mb_mesh *low, int width, int height, int tile_size,
                               mb_raster_bins *bins, mb_error *err)
{
    return mb_raster_bins_build_wrap(low, width, height, tile_size, MB_UV_WRAP_REPEAT, bins, err);
}

mb_result mb_raster_bins_build_wrap(const mb_mesh *low, int width, int height, int tile_size,
                                    mb_uv_wrap uv_wrap, mb_raster_bins *bins, mb_error *err)
{
    if (!bins)
        return mb_error_set(err, MB_ERR_USAGE, "raster: no bins given");
    memset(bins, 0, sizeof *bins);
    if (!low || !low->uvs)
        return mb_error_set(err, MB_ERR_INPUT, "raster: the low poly has no UVs");
    if (width <= 0 || height <= 0 || tile_size <= 0)
        return mb_error_set(err, MB_ERR_USAGE, "raster: invalid size %dx%d, tile %d", width, height,
                            tile_size);
    if (uv_wrap != MB_UV_WRAP_REPEAT && uv_wrap != MB_UV_WRAP_CLIP)
        return mb_error_set(err, MB_ERR_USAGE, "raster: unknown UV wrap rule %d", (int)uv_wrap);
    if (low->triangle_count >= MB_NO_TRIANGLE)
        return mb_error_set(err, MB_ERR_INPUT, "raster: %zu triangles is too many",
                            low->triangle_count);
    int tiles_x = (width + tile_size - 1) / tile_size;
    int tiles_y = (height + tile_size - 1) / tile_size;
    size_t tile_count = (size_t)tiles_x * (size_t)tiles_y;
    uint64_t *counts = calloc(tile_count + 1, sizeof *counts);
    if (!counts)
        return mb_error_set(err, MB_ERR_NOMEM, "raster: out of memory for %zu tiles", tile_count);

    /* Two passes over the triangles (count, then fill) keep each tile's list ascending without
     * a sort. */
    uint64_t clipped = 0;
    for (int pass = 0; pass < 2; ++pass) {
        for (size_t t = 0; t < low->triangle_count; ++t) {
            mb_raster_tri tri;
            int x0, x1, y0, y1;
            if (!mb_raster_tri_setup(low, t, width, height, uv_wrap, &tri))
                continue;
            clipped += pass == 0 && mb_tri_clipped(&tri, width, height);
            if (!mb_tri_texel_range(&tri, width, height, &x0, &x1, &y0, &y1))
                continue;
            for (int ty = y0 / tile_size; ty <= y1 / tile_size; ++ty)
                for (int tx = x0 / tile_size; tx <= x1 / tile_size; ++tx) {
                    size_t tile = (size_t)ty * tiles_x + tx;
                    if (pass == 0)
                        counts[tile + 1]++;
                    else
                        bins->triangles[counts[tile]++] = (uint32_t)t;
                }
        }
        if (pass == 0) {
            for (size_t i = 0; i < tile_count; ++i)
                counts[i + 1] += counts[i];
            uint64_t total = counts[tile_count];
            if (total > UINT32_MAX) {
                free(counts);
                return mb_error_set(err, MB_ERR_NOMEM, "raster: %llu tile entries is too many",
                                    (unsigned long long)total);
            }
            bins->offsets = malloc((tile_count + 1) * sizeof *bins->offsets);
            bins->triangles = malloc((total ? total : 1) * sizeof *bins->triangles);
            if (!bins->offsets || !bins->triangles) {
                free(counts);
                mb_raster_bins_free(bins);
                return mb_error_set(err, MB_ERR_NOMEM, "raster: out of memory for %llu tile entries",
                                    (unsigned long long)total);
            }
            for (size_t i = 0; i <= tile_count; ++i)
                bins->offsets[i] = (uint32_t)counts[i];
        }
    }
    free(counts);
    bins->width = width;
    bins->height = height;
    bins->tile_size = tile_size;
    bins->tiles_x = tiles_x;
    bins->tiles_y = tiles_y;
    bins->uv_wrap = uv_wrap;
    bins->clipped_triangles = clipped;
    return MB_OK;
}

void mb_raster_bins_free(mb_raster_bins *bins)
{
    if (!bins)
        return;
    free(bins->offsets);
    free(bins->triangles);
    memset(bins, 0, sizeof *bins);
}

void mb_raster_tile_rect(const mb_raster_bins *bins, int tile, int *x0, int *y0, int *w, int *h)
{
    int ts = bins->tile_size;
    int tx = tile % bins->tiles_x, ty = tile / bins->tiles_x;
    *x0 = tx * ts;
    *y0 = ty * ts;
    *w = bins->width - *x0 < ts ? bins->width - *x0 : ts;
    *h = bins->height - *y0 < ts ? bins->height - *y0 : ts;
}

/* Clips the inclusive texel range [x0, x1] x [y0, y1] to the rectangle (rx0, ry0, rw, rh). */
static void clip_range(int rx0, int ry0, int rw, int rh, int *x0, int *x1, int *y0, int *y1)
{
    if (*x0 < rx0) *x0 = rx0;
    if (*y0 < ry0) *y0 = ry0;
    if (*x1 > rx0 + rw - 1) *x1 = rx0 + rw - 1;
    if (*y1 > ry0 + rh - 1) *y1 = ry0 + rh - 1;
}

/* mb_tri_texel_range clipped to the rectangle of `tile`; the clipped range may be empty (then
 * x0 > x1 or y0 > y1 and the callers' loops do nothing). */
static int mb_tri_tile_range(const mb_mesh *low, const mb_raster_bins *bins, int tile, uint32_t t,
                             mb_raster_tri *tri, int *x0, int *x1, int *y0, int *y1)
{
    int tx0, ty0, tw, th;
    if (!mb_raster_tri_setup(low, t, bins->width, bins->height, bins->uv_wrap, tri) ||
        !mb_tri_texel_range(tri, bins->width, bins->height, x0, x1, y0, y1))
        return 0;
    mb_raster_tile_rect(bins, tile, &tx0, &ty0, &tw, &th);
    clip_range(tx0, ty0, tw, th, x0, x1, y0, y1);
    return 1;
}

/* mb_tri_tile_range clipped further to the rectangle (rx0, ry0, rw, rh) inside the tile. */
static int mb_tri_rect_range(const mb_mesh *low, const mb_raster_bins *bins, int tile, uint32_t t, int rx0, int ry0,
                             int rw, int rh, mb_raster_tri *tri, int *x0, int *x1, int *y0, int *y1)
{
    if (!mb_tri_tile_range(low, bins, tile, t, tri, x0, x1, y0, y1))
        return 0;
    clip_range(rx0, ry0, rw, rh, x0, x1, y0, y1);
    return 1;
}

/* mb_raster_tile_points over the texels of the rectangle (tx0, ty0, tw, th) of tile `tile`
 * only: every rule is a texel's own, so each texel gets what the whole tile's call gives it. */
static void raster_rect_points(const mb_mesh *low, const mb_raster_bins *bins, int tile, int tx0, int ty0, int tw,
                               int th, int count, const double (*offsets)[2], int per_texel,
                               mb_texel_sample *samples, mb_raster_tile_stats *stats)
{
    const int KK = count < 1 ? 1 : count;
    size_t n = (size_t)tw * th * KK;
    for (size_t i = 0; i < n; ++i) {
        samples[i].triangle = MB_NO_TRIANGLE;
        samples[i].bary[0] = samples[i].bary[1] = samples[i].bary[2] = 0.0f;
    }
    mb_raster_tile_stats st = {0, 0};
    const uint32_t *list = bins->triangles + bins->offsets[tile];
    uint32_t list_len = bins->offsets[tile + 1] - bins->offsets[tile];

    /* Pass 1: sample positions inside triangles, lowest index first. A position hit again marks
     * its texel as overlapping through the sign bit of its bary[0] (stored values are +0 or
     * more), so the function needs no scratch memory and cannot fail; cleared at the end. */
    for (uint32_t li = 0; li < list_len; ++li) {
        uint32_t t = list[li];
        mb_raster_tri tri;
        int x0, x1, y0, y1;
        if (!mb_tri_rect_range(low, bins, tile, t, tx0, ty0, tw, th, &tri, &x0, &x1, &y0, &y1))
            continue;
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) {
                const size_t texel = (size_t)(y - ty0) * tw + (size_t)(x - tx0);
                const double(*off)[2] = offsets + (per_texel ? texel * (size_t)KK : 0);
                mb_texel_sample *ts = samples + texel * KK;
                for (int j = 0; j < KK; ++j) {
                    double py = y + off[j][1];
                    if (py < tri.min_y || py > tri.max_y)
                        continue;
                    double px = x + off[j][0];
                    double E[3];
                    int inside = 1;
                    for (int k = 0; k < 3 && inside; ++k) {
                        const mb_edge *e = &tri.edge[k];
                        E[k] = e->sign * (mb_edge_row_term(e, py) - mb_edge_col_term(e, px));
                        inside = mb_edge_inside(e, E[k]);
                    }
                    if (!inside || !(E[0] + E[1] + E[2] > 0.0))
                        continue;
                    mb_texel_sample *s = ts + j;
                    if (s->triangle == MB_NO_TRIANGLE)
                        mb_store_bary(s, t, E);
                    else
                        s->bary[0] = -fabsf(s->bary[0]);  /* sign set, even for +0 */
                }
            }
    }

    /* Overlap flags are read and cleared before the fallback, which writes no flags. */
    for (int i = 0; i < tw * th; ++i) {
        mb_texel_sample *ts = samples + (size_t)i * KK;
        int overlap = 0;
        for (int s = 0; s < KK; ++s)
            if (signbit(ts[s].bary[0])) {
                overlap = 1;
                ts[s].bary[0] = fabsf(ts[s].bary[0]);
            }
        st.overlap_texels += (uint32_t)overlap;
    }

    /* Pass 2, conservative fallback: a texel with no position inside any triangle takes, at each
     * position, the closest point of the lowest-index triangle that touches it. Once assigned
     * it no longer looks empty, so later (higher-index) triangles leave it alone. */
    for (uint32_t li = 0; li < list_len; ++li) {
        uint32_t t = list[li];
        mb_raster_tri tri;
        int x0, x1, y0, y1;
        if (!mb_tri_rect_range(low, bins, tile, t, tx0, ty0, tw, th, &tri, &x0, &x1, &y0, &y1))
            continue;
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) {
                const size_t texel = (size_t)(y - ty0) * tw + (size_t)(x - tx0);
                const double(*off)[2] = offsets + (per_texel ? texel * (size_t)KK : 0);
                mb_texel_sample *ts = samples + texel * KK;
                int empty = 1;
                for (int s = 0; s < KK && empty; ++s)
                    empty = ts[s].triangle == MB_NO_TRIANGLE;
                if (!empty || !mb_tri_touches_texel(&tri, x, y))
                    continue;
                for (int j = 0; j < KK; ++j) {
                    double bary[3];
                    mb_closest_bary(&tri, x + off[j][0], y + off[j][1], bary);
                    mb_store_bary(&ts[j], t, bary);
                }
            }
    }

    for (int i = 0; i < tw * th; ++i) {
        const mb_texel_sample *ts = samples + (size_t)i * KK;
        for (int s = 0; s < KK; ++s)
            if (ts[s].triangle != MB_NO_TRIANGLE) {
                st.covered_texels++;
                break;
            }
    }
    if (stats)
        *stats = st;
}

void mb_raster_tile_points(const mb_mesh *low, const mb_raster_bins *bins, int tile, int count,
                           const double (*offsets)[2], int per_texel, mb_texel_sample *samples,
                           mb_raster_tile_stats *stats)
{
    int tx0, ty0, tw, th;
    mb_raster_tile_rect(bins, tile, &tx0, &ty0, &tw, &th);
    raster_rect_points(low, bins, tile, tx0, ty0, tw, th, count, offsets, per_texel, samples, stats);
}

void mb_raster_texel_points(const mb_mesh *low, const mb_raster_bins *bins, int tile, int x, int y, int count,
                            const double (*offsets)[2], mb_texel_sample *samples)
{
    raster_rect_points(low, bins, tile, x, y, 1, 1, count, offsets, 0, samples, NULL);
}

void mb_raster_tile(const mb_mesh *low, const mb_raster_bins *bins, int tile, int supersample,
                    mb_texel_sample *samples, mb_raster_tile_stats *stats)
{
    const int K = supersample < 1 ? 1 : supersample > MB_RASTER_MAX_K ? MB_RASTER_MAX_K : supersample;
    double offsets[MB_RASTER_MAX_K * MB_RASTER_MAX_K][2];
    for (int b = 0; b < K; ++b)
        for (int a = 0; a < K; ++a) {
            offsets[b * K + a][0] = (a + 0.5) / K;
            offsets[b * K + a][1] = (b + 0.5) / K;
        }
    mb_raster_tile_points(low, bins, tile, K * K, (const double(*)[2])offsets, 0, samples, stats);
}

mb_result mb_raster_uv_overlap(const mb_mesh *low, int res, double *fraction, mb_error *err)
{
    if (fraction)
        *fraction = 0.0;
    if (!fraction || res <= 0)
        return mb_error_set(err, MB_ERR_USAGE, "raster: invalid overlap resolution %d", res);
    mb_raster_bins bins;
    mb_result r = mb_raster_bins_build(low, res, res, 64, &bins, err);
    if (r != MB_OK)
        return r;
    mb_texel_sample *samples = malloc((size_t)64 * 64 * sizeof *samples);
    if (!samples) {
        mb_raster_bins_free(&bins);
        return mb_error_set(err, MB_ERR_NOMEM, "raster: out of memory for a tile");
    }
    uint64_t covered = 0, overlap = 0;
    for (int tile = 0; tile < bins.tiles_x * bins.tiles_y; ++tile) {
        mb_raster_tile_stats st;
        mb_raster_tile(low, &bins, tile, 1, samples, &st);
        covered += st.covered_texels;
        overlap += st.overlap_texels;
    }
    free(samples);
    mb_raster_bins_free(&bins);
    *fraction = covered ? (double)overlap / (double)covered : 0.0;
    return MB_OK;
}
