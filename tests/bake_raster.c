/* bake_raster.c - UV rasterization: coverage rules, barycentrics, sub-positions, bins. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bake/raster.h"

/* ---------------------------------------------------------------- helpers */

/* A mesh of `count` independent triangles given by their corner UVs (6 floats each). */
static void make_uv_mesh(mb_mesh *mesh, const float *uvs, size_t count)
{
    mb_error err = {{0}};
    assert_int_equal(mb_mesh_alloc(mesh, 3 * count, count, 0, 0, 1, &err), MB_OK);
    for (size_t t = 0; t < count; ++t)
        for (int c = 0; c < 3; ++c) {
            size_t v = 3 * t + c;
            mesh->indices[v] = (uint32_t)v;
            mesh->positions[3 * v + 0] = uvs[6 * t + 2 * c];
            mesh->positions[3 * v + 1] = 0.0;
            mesh->positions[3 * v + 2] = uvs[6 * t + 2 * c + 1];
            mesh->uvs[6 * t + 2 * c] = uvs[6 * t + 2 * c];
            mesh->uvs[6 * t + 2 * c + 1] = uvs[6 * t + 2 * c + 1];
        }
}

/* A whole atlas rasterized tile by tile, samples in atlas order (texel-major, row-major). */
typedef struct atlas {
    int width, height, K;
    mb_texel_sample *samples;  /* width * height * K * K */
    uint64_t covered, overlap; /* summed tile stats */
} atlas;

static void rasterize_wrap(const mb_mesh *mesh, int width, int height, int tile_size, int K,
                           mb_uv_wrap wrap, atlas *out)
{
    mb_error err = {{0}};
    mb_raster_bins bins;
    assert_int_equal(mb_raster_bins_build_wrap(mesh, width, height, tile_size, wrap, &bins, &err), MB_OK);
    int KK = K * K;
    out->width = width;
    out->height = height;
    out->K = K;
    out->covered = out->overlap = 0;
    out->samples = malloc((size_t)width * height * KK * sizeof *out->samples);
    mb_texel_sample *tile_samples = malloc((size_t)tile_size * tile_size * KK * sizeof *tile_samples);
    assert_non_null(out->samples);
    assert_non_null(tile_samples);
    for (int tile = 0; tile < bins.tiles_x * bins.tiles_y; ++tile) {
        int x0, y0, w, h;
        mb_raster_tile_rect(&bins, tile, &x0, &y0, &w, &h);
        mb_raster_tile_stats st;
        mb_raster_tile(mesh, &bins, tile, K, tile_samples, &st);
        out->covered += st.covered_texels;
        out->overlap += st.overlap_texels;
        for (int y = 0; y < h; ++y)
            memcpy(out->samples + ((size_t)(y0 + y) * width + x0) * KK,
                   tile_samples + (size_t)y * w * KK, (size_t)w * KK * sizeof *tile_samples);
    }
    free(tile_samples);
    mb_raster_bins_free(&bins);
}

/* rasterize_wrap with the default rule (MB_UV_WRAP_REPEAT). */
static void rasterize(const mb_mesh *mesh, int width, int height, int tile_size, int K, atlas *out)
{
    rasterize_wrap(mesh, width, height, tile_size, K, MB_UV_WRAP_REPEAT, out);
}

static const mb_texel_sample *texel(const atlas *a, int x, int y, int s)
{
    return a->samples + ((size_t)y * a->width + x) * a->K * a->K + s;
}

/* Sample position s of texel (x, y) in pixel space, as raster.h defines it. */
static void sample_pos(const atlas *a, int x, int y, int s, double *px, double *py)
{
    int sa = s % a->K, sb = s / a->K;
    *px = x + (sa + 0.5) / a->K;
    *py = y + (sb + 0.5) / a->K;
}

/* Reference classification of pixel position (x, y) against triangle t of mesh scaled to
 * W x H: 1 when inside every edge by more than margin pixels, -1 when outside some edge by more
 * than margin, 0 near an edge. */
static int classify(const mb_mesh *mesh, size_t t, int W, int H, double x, double y, double margin)
{
    double px[3], py[3];
    for (int c = 0; c < 3; ++c) {
        px[c] = (double)mesh->uvs[6 * t + 2 * c] * W;
        py[c] = (double)mesh->uvs[6 * t + 2 * c + 1] * H;
    }
    double area2 = (px[1] - px[0]) * (py[2] - py[0]) - (px[2] - px[0]) * (py[1] - py[0]);
    int inside = 1;
    for (int k = 0; k < 3; ++k) {
        int a = (k + 1) % 3, b = (k + 2) % 3;
        double ex = px[b] - px[a], ey = py[b] - py[a];
        double d = (ex * (y - py[a]) - ey * (x - px[a])) / sqrt(ex * ex + ey * ey);
        if (area2 < 0)
            d = -d;
        if (d < -margin)
            return -1;
        if (d <= margin)
            inside = 0;
    }
    return inside;
}

/* Pixel-space point the sample's barycentrics give on its triangle. */
static void interpolate(const mb_mesh *mesh, const mb_texel_sample *s, int W, int H,
                        double *x, double *y)
{
    *x = *y = 0.0;
    for (int c = 0; c < 3; ++c) {
        *x += s->bary[c] * (double)mesh->uvs[6 * s->triangle + 2 * c] * W;
        *y += s->bary[c] * (double)mesh->uvs[6 * s->triangle + 2 * c + 1] * H;
    }
}

static void assert_bary_valid(const mb_texel_sample *s)
{
    double sum = 0.0;
    for (int c = 0; c < 3; ++c) {
        assert_true(isfinite(s->bary[c]));
        assert_true(s->bary[c] >= 0.0f && s->bary[c] <= 1.0f);
        assert_false(signbit(s->bary[c]));
        sum += s->bary[c];
    }
    assert_true(fabs(sum - 1.0) < 1e-6);
}

/* Unit square [0,1]^2 as two triangles sharing the diagonal from (0,0) to (1,1) (main != 0) or
 * from (1,0) to (0,1); `flip` reverses the second triangle's winding. */
static void make_quad(mb_mesh *mesh, int main_diagonal, int flip)
{
    float main_tris[12] = {0, 0, 1, 0, 1, 1, /**/ 0, 0, 1, 1, 0, 1};
    float anti_tris[12] = {1, 0, 0, 1, 0, 0, /**/ 1, 0, 1, 1, 0, 1};
    float *uv = main_diagonal ? main_tris : anti_tris;
    if (flip) {
        float tu = uv[8], tv = uv[9];
        uv[8] = uv[10]; uv[9] = uv[11];
        uv[10] = tu; uv[11] = tv;
    }
    make_uv_mesh(mesh, uv, 2);
}

/* Every texel has all its positions owned by exactly one triangle; owner agrees with the
 * reference wherever a position is clearly inside one triangle. */
static void check_covers_once(const mb_mesh *mesh, int W, int H, int K)
{
    atlas a;
    rasterize(mesh, W, H, 16, K, &a);
    assert_int_equal(a.covered, (uint64_t)W * H);
    assert_int_equal(a.overlap, 0);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x)
            for (int s = 0; s < K * K; ++s) {
                const mb_texel_sample *ts = texel(&a, x, y, s);
                assert_true(ts->triangle < mesh->triangle_count);
                assert_bary_valid(ts);
                double px, py;
                sample_pos(&a, x, y, s, &px, &py);
                for (size_t t = 0; t < mesh->triangle_count; ++t)
                    if (classify(mesh, t, W, H, px, py, 1e-9) == 1)
                        assert_int_equal(ts->triangle, t);
            }
    free(a.samples);
}

/* ---------------------------------------------------------------- coverage rules */

static void test_quad_covers_every_texel_once(void **state)
{
    (void)state;
    static const int sizes[][2] = {{7, 5}, {64, 64}, {1000, 3}, {1, 1}, {3, 7}, {33, 17}, {5, 5}};
    for (size_t i = 0; i < sizeof sizes / sizeof sizes[0]; ++i)
        for (int diag = 0; diag < 2; ++diag)
            for (int flip = 0; flip < 2; ++flip) {
                mb_mesh mesh;
                make_quad(&mesh, diag, flip);
                check_covers_once(&mesh, sizes[i][0], sizes[i][1], 1);
                if (sizes[i][0] * sizes[i][1] < 5000)
                    check_covers_once(&mesh, sizes[i][0], sizes[i][1], 2);
                mb_mesh_free(&mesh);
            }
}

static void test_diagonal_through_texel_centres(void **state)
{
    (void)state;
    /* At W == H the diagonals pass exactly through texel centres: the tie rule decides them. */
    mb_mesh mesh;
    make_quad(&mesh, 1, 0);
    atlas a;
    rasterize(&mesh, 64, 64, 16, 1, &a);
    int on_edge_owned[2] = {0, 0};
    for (int i = 0; i < 64; ++i)
        on_edge_owned[texel(&a, i, i, 0)->triangle]++;
    assert_int_equal(on_edge_owned[0] + on_edge_owned[1], 64);
    /* One edge, one tie decision: every centre on it goes to the same side. */
    assert_true(on_edge_owned[0] == 0 || on_edge_owned[1] == 0);
    assert_int_equal(a.overlap, 0);
    free(a.samples);
    mb_mesh_free(&mesh);
}

static void test_top_left_rule_as_documented(void **state)
{
    (void)state;
    /* Ties go to the triangle for which the shared edge is "top-left": inward normal (A, B)
     * with A > 0 (the triangle right of the edge) or A == 0 and B > 0 (the triangle below it,
     * v pointing down). */
    atlas a;
    mb_mesh mesh;
    /* Diagonal (0,0)-(1,1): triangle 0 holds y < x, so its inward normal is (+1, -1). */
    make_quad(&mesh, 1, 0);
    rasterize(&mesh, 16, 16, 16, 1, &a);
    for (int i = 0; i < 16; ++i)
        assert_int_equal(texel(&a, i, i, 0)->triangle, 0);
    free(a.samples);
    mb_mesh_free(&mesh);
    /* Horizontal edge v = 0.5 through the centres of row 2 of an 8x5 atlas: the lower one wins. */
    float horizontal[12] = {0, 0.5f, 1, 0.5f, 0.5f, 0, /**/ 0, 0.5f, 1, 0.5f, 0.5f, 1};
    make_uv_mesh(&mesh, horizontal, 2);
    rasterize(&mesh, 8, 5, 16, 1, &a);
    for (int x = 0; x < 8; ++x)
        assert_int_equal(texel(&a, x, 2, 0)->triangle, 1);
    free(a.samples);
    mb_mesh_free(&mesh);
    /* Vertical edge u = 0.5 through the centres of column 3 of a 7x8 atlas: the right one wins. */
    float vertical[12] = {0.5f, 0, 0.5f, 1, 0, 0.5f, /**/ 0.5f, 0, 0.5f, 1, 1, 0.5f};
    make_uv_mesh(&mesh, vertical, 2);
    rasterize(&mesh, 7, 8, 16, 1, &a);
    for (int y = 0; y < 8; ++y)
        assert_int_equal(texel(&a, 3, y, 0)->triangle, 1);
    free(a.samples);
    mb_mesh_free(&mesh);
}

static void test_fan_around_vertex_on_texel_centre(void **state)
{
    (void)state;
    /* Four triangles around (0.5, 0.5), which at odd sizes is a texel centre, as is every point
     * of the diagonals at 7x7 and 9x9. */
    float fan[24] = {0.5f, 0.5f, 0, 0, 1, 0, /**/ 0.5f, 0.5f, 1, 0, 1, 1,
                     0.5f, 0.5f, 1, 1, 0, 1, /**/ 0.5f, 0.5f, 0, 1, 0, 0};
    mb_mesh mesh;
    make_uv_mesh(&mesh, fan, 4);
    check_covers_once(&mesh, 7, 7, 1);
    check_covers_once(&mesh, 9, 9, 3);
    check_covers_once(&mesh, 9, 5, 1);
    mb_mesh_free(&mesh);
}

static void test_jittered_grid_is_watertight(void **state)
{
    (void)state;
    /* A grid of quads over [0.05, 0.95]^2 whose interior vertices are jittered to arbitrary
     * floats, diagonals and windings alternating: every sample position inside the outline is
     * owned by exactly one triangle (no cracks, no double ownership on shared edges). */
    enum { N = 13 };
    float vu[N + 1][N + 1], vv[N + 1][N + 1];
    uint32_t h = 99u;
    for (int j = 0; j <= N; ++j)
        for (int i = 0; i <= N; ++i) {
            int interior = i > 0 && j > 0 && i < N && j < N;
            h = h * 1664525u + 1013904223u;
            float ju = interior ? ((float)(h >> 8) / (float)(1 << 24) - 0.5f) * 0.6f : 0.0f;
            h = h * 1664525u + 1013904223u;
            float jv = interior ? ((float)(h >> 8) / (float)(1 << 24) - 0.5f) * 0.6f : 0.0f;
            vu[j][i] = 0.05f + 0.9f * (i + ju) / N;
            vv[j][i] = 0.05f + 0.9f * (j + jv) / N;
        }
    float uv[N * N * 12];
    size_t t = 0;
    for (int j = 0; j < N; ++j)
        for (int i = 0; i < N; ++i) {
            int c[4][2] = {{i, j}, {i + 1, j}, {i + 1, j + 1}, {i, j + 1}};
            int order[2][2][3] = {{{0, 1, 2}, {0, 2, 3}}, {{1, 2, 3}, {1, 3, 0}}};
            for (int k = 0; k < 2; ++k, ++t)
                for (int q = 0; q < 3; ++q) {
                    /* Odd triangles run clockwise. */
                    int corner = order[(i + j) % 2][k][t % 2 ? 2 - q : q];
                    uv[6 * t + 2 * q] = vu[c[corner][1]][c[corner][0]];
                    uv[6 * t + 2 * q + 1] = vv[c[corner][1]][c[corner][0]];
                }
        }
    mb_mesh mesh;
    make_uv_mesh(&mesh, uv, t);
    static const int sizes[][3] = {{97, 83, 3}, {256, 256, 2}, {64, 64, 4}};
    for (size_t s = 0; s < 3; ++s) {
        int W = sizes[s][0], H = sizes[s][1], K = sizes[s][2];
        atlas a;
        rasterize(&mesh, W, H, 32, K, &a);
        assert_int_equal(a.overlap, 0);
        size_t checked = 0;
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x)
                for (int q = 0; q < K * K; ++q) {
                    double px, py;
                    sample_pos(&a, x, y, q, &px, &py);
                    if (px > 0.05f * W + 1e-6 && px < 0.95f * W - 1e-6 &&
                        py > 0.05f * H + 1e-6 && py < 0.95f * H - 1e-6) {
                        checked++;
                        assert_true(texel(&a, x, y, q)->triangle < t);
                    }
                }
        assert_true(checked > (size_t)(W * H * K * K) / 2);
        free(a.samples);
    }
    mb_mesh_free(&mesh);
}

static void test_mirrored_winding_rasterizes_identically(void **state)
{
    (void)state;
    float tri[6] = {0.1234567f, 0.0876543f, 0.9123457f, 0.3456789f, 0.3987654f, 0.8765432f};
    float rev[6] = {tri[0], tri[1], tri[4], tri[5], tri[2], tri[3]};
    /* Geometric mirror u -> 1 - u: the texel set mirrors too (no position lies on an edge). */
    float mir[6] = {1 - tri[0], tri[1], 1 - tri[2], tri[3], 1 - tri[4], tri[5]};
    mb_mesh m0, m1, m2;
    make_uv_mesh(&m0, tri, 1);
    make_uv_mesh(&m1, rev, 1);
    make_uv_mesh(&m2, mir, 1);
    for (int K = 1; K <= 2; ++K) {
        atlas a0, a1, a2;
        rasterize(&m0, 50, 40, 16, K, &a0);
        rasterize(&m1, 50, 40, 16, K, &a1);
        rasterize(&m2, 50, 40, 16, K, &a2);
        assert_true(a0.covered > 500);
        assert_int_equal(a0.covered, a1.covered);
        assert_int_equal(a0.covered, a2.covered);
        for (int y = 0; y < 40; ++y)
            for (int x = 0; x < 50; ++x)
                for (int s = 0; s < K * K; ++s) {
                    const mb_texel_sample *s0 = texel(&a0, x, y, s), *s1 = texel(&a1, x, y, s);
                    assert_int_equal(s0->triangle, s1->triangle);
                    /* Corner 1 and 2 swapped places. */
                    assert_true(fabsf(s0->bary[0] - s1->bary[0]) < 1e-6f);
                    assert_true(fabsf(s0->bary[1] - s1->bary[2]) < 1e-6f);
                    assert_true(fabsf(s0->bary[2] - s1->bary[1]) < 1e-6f);
                    /* Mirrored texel column; sub-position a mirrors to K - 1 - a. */
                    int ms = (s / K) * K + (K - 1 - s % K);
                    const mb_texel_sample *s2 = texel(&a2, 49 - x, y, ms);
                    assert_int_equal(s0->triangle, s2->triangle);
                    if (s0->triangle != MB_NO_TRIANGLE)
                        for (int c = 0; c < 3; ++c)
                            assert_true(fabsf(s0->bary[c] - s2->bary[c]) < 1e-5f);
                }
        free(a0.samples);
        free(a1.samples);
        free(a2.samples);
    }
    mb_mesh_free(&m0);
    mb_mesh_free(&m1);
    mb_mesh_free(&m2);
}

static void test_overlap_lowest_index_wins(void **state)
{
    (void)state;
    /* Triangle 1 is large, triangle 0 small and inside it, triangle 2 crosses both. */
    float uv[18] = {0.3012f, 0.3023f, 0.6987f, 0.3311f, 0.4521f, 0.7034f,
                    0.0113f, 0.0207f, 0.9821f, 0.0431f, 0.4902f, 0.9712f,
                    0.5537f, 0.1029f, 0.9417f, 0.8874f, 0.6121f, 0.9466f};
    mb_mesh mesh;
    make_uv_mesh(&mesh, uv, 3);
    const int W = 80, H = 70;
    atlas a;
    rasterize(&mesh, W, H, 16, 1, &a);
    uint64_t ref_overlap = 0, unsure = 0, ref_covered = 0;
    int seen[3] = {0, 0, 0};
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const mb_texel_sample *ts = texel(&a, x, y, 0);
            int inside = 0, first = -1, near = 0;
            for (int t = 0; t < 3; ++t) {
                int c = classify(&mesh, t, W, H, x + 0.5, y + 0.5, 1e-9);
                near |= c == 0;
                if (c == 1) {
                    inside++;
                    if (first < 0)
                        first = t;
                }
            }
            if (near) {
                unsure++;
                continue;
            }
            ref_covered += inside > 0;
            ref_overlap += inside >= 2;
            if (inside) {
                assert_int_equal(ts->triangle, (uint32_t)first);
                seen[first]++;
            }
        }
    assert_int_equal(unsure, 0);
    assert_true(seen[0] > 0 && seen[1] > 0 && seen[2] > 0);
    assert_true(ref_overlap > 100);
    assert_int_equal(a.overlap, ref_overlap);
    /* Coverage adds at most the fallback texels along the outline. */
    assert_true(a.covered >= ref_covered);
    free(a.samples);
    mb_mesh_free(&mesh);
}

static void test_sliver_gets_texels(void **state)
{
    (void)state;
    /* About 205 x 0.0002 texels: aspect about 1e6, far thinner than a texel, tilted. */
    const int W = 256, H = 256;
    float len_u = 0.8f, len_v = 0.3f;
    float uv[6] = {0.1f, 0.2f, 0.1f + len_u, 0.2f + len_v, 0.5f, 0.35f + 8e-7f};
    mb_mesh mesh;
    make_uv_mesh(&mesh, uv, 1);
    for (int K = 1; K <= 2; ++K) {
        atlas a;
        rasterize(&mesh, W, H, 64, K, &a);
        assert_true(a.covered >= 200);
        int x_lo = (int)(0.1f * W) + 1, x_hi = (int)((0.1f + len_u) * W) - 1;
        for (int x = x_lo; x <= x_hi; ++x) {
            int column_hits = 0;
            for (int y = 0; y < H; ++y)
                for (int s = 0; s < K * K; ++s) {
                    const mb_texel_sample *ts = texel(&a, x, y, s);
                    if (ts->triangle == MB_NO_TRIANGLE)
                        continue;
                    column_hits++;
                    assert_int_equal(ts->triangle, 0);
                    assert_bary_valid(ts);
                    /* The closest point is on the sliver and within reach of the texel. */
                    double px, py, qx, qy;
                    sample_pos(&a, x, y, s, &px, &py);
                    interpolate(&mesh, ts, W, H, &qx, &qy);
                    assert_true(hypot(qx - px, qy - py) <= 1.5);
                }
            assert_true(column_hits > 0);
        }
        free(a.samples);
    }
    mb_mesh_free(&mesh);
}

static void test_zero_area_emits_nothing(void **state)
{
    (void)state;
    float uv[12] = {0.1f, 0.1f, 0.5f, 0.5f, 0.9f, 0.9f, /* collinear */
                    0.3f, 0.7f, 0.3f, 0.7f, 0.3f, 0.7f}; /* a point */
    mb_mesh mesh;
    make_uv_mesh(&mesh, uv, 2);
    mb_error err = {{0}};
    mb_raster_bins bins;
    assert_int_equal(mb_raster_bins_build(&mesh, 32, 32, 8, &bins, &err), MB_OK);
    assert_int_equal(bins.offsets[bins.tiles_x * bins.tiles_y], 0);
    mb_raster_bins_free(&bins);
    atlas a;
    rasterize(&mesh, 32, 32, 8, 2, &a);
    assert_int_equal(a.covered, 0);
    for (size_t i = 0; i < 32 * 32 * 4; ++i)
        assert_int_equal(a.samples[i].triangle, MB_NO_TRIANGLE);
    free(a.samples);
    mb_mesh_free(&mesh);
}

/* ---------------------------------------------------------------- barycentrics and positions */

static void test_barycentrics_reproduce_position(void **state)
{
    (void)state;
    float uv[12] = {0.05f, 0.07f, 0.93f, 0.12f, 0.41f, 0.95f,
                    0.97f, 0.61f, 0.52f, 0.98f, 0.88f, 0.31f};
    mb_mesh mesh;
    make_uv_mesh(&mesh, uv, 2);
    static const int sizes[][2] = {{64, 64}, {37, 53}, {100, 9}};
    for (size_t i = 0; i < 3; ++i)
        for (int K = 1; K <= 3; ++K) {
            int W = sizes[i][0], H = sizes[i][1];
            atlas a;
            rasterize(&mesh, W, H, 16, K, &a);
            size_t interior = 0;
            for (int y = 0; y < H; ++y)
                for (int x = 0; x < W; ++x)
                    for (int s = 0; s < K * K; ++s) {
                        const mb_texel_sample *ts = texel(&a, x, y, s);
                        if (ts->triangle == MB_NO_TRIANGLE)
                            continue;
                        assert_bary_valid(ts);
                        double px, py, qx, qy;
                        sample_pos(&a, x, y, s, &px, &py);
                        interpolate(&mesh, ts, W, H, &qx, &qy);
                        if (classify(&mesh, ts->triangle, W, H, px, py, 0.0) >= 0) {
                            interior++;
                            if (!(fabs(qx - px) < 1e-5 && fabs(qy - py) < 1e-5))
                                print_error("W %d H %d K %d texel %d %d s %d tri %u: sample (%.9g, %.9g) "
                                            "bary (%.9g %.9g %.9g) gives (%.9g, %.9g)\n", W, H, K, x, y,
                                            s, ts->triangle, px, py, ts->bary[0], ts->bary[1],
                                            ts->bary[2], qx, qy);
                            assert_true(fabs(qx - px) < 1e-5 && fabs(qy - py) < 1e-5);
                        } else {
                            /* Fallback: a point of the triangle near the texel, no extrapolation. */
                            assert_true(fabs(qx - px) <= 1.0 && fabs(qy - py) <= 1.0);
                        }
                    }
            assert_true(interior > (size_t)(W * H * K * K) / 4);
            free(a.samples);
        }
    mb_mesh_free(&mesh);
}

static void test_supersample_sub_position_order(void **state)
{
    (void)state;
    for (int K = 2; K <= 3; ++K) {
        /* Band of the top 1/K (row b == 0) and, separately, of the left 1/K (column a == 0) of a
         * 1x1 atlas: only those sub-positions are covered, in row-major order s = b * K + a. */
        float f = 1.0f / K;
        float top[12] = {0, 0, 1, 0, 1, f, /**/ 0, 0, 1, f, 0, f};
        float left[12] = {0, 0, f, 0, f, 1, /**/ 0, 0, f, 1, 0, 1};
        mb_mesh mt, ml;
        make_uv_mesh(&mt, top, 2);
        make_uv_mesh(&ml, left, 2);
        atlas at, al;
        rasterize(&mt, 1, 1, 4, K, &at);
        rasterize(&ml, 1, 1, 4, K, &al);
        for (int s = 0; s < K * K; ++s) {
            int a = s % K, b = s / K;
            assert_int_equal(at.samples[s].triangle != MB_NO_TRIANGLE, b == 0);
            assert_int_equal(al.samples[s].triangle != MB_NO_TRIANGLE, a == 0);
        }
        free(at.samples);
        free(al.samples);
        mb_mesh_free(&mt);
        mb_mesh_free(&ml);
    }
    /* On a larger atlas each sub-position's barycentrics give back its documented position. */
    float tri[6] = {0.02f, 0.03f, 0.97f, 0.08f, 0.35f, 0.99f};
    mb_mesh mesh;
    make_uv_mesh(&mesh, tri, 1);
    atlas a;
    rasterize(&mesh, 20, 12, 8, 3, &a);
    for (int y = 0; y < 12; ++y)
        for (int x = 0; x < 20; ++x)
            for (int s = 0; s < 9; ++s) {
                double px = x + (s % 3 + 0.5) / 3, py = y + (s / 3 + 0.5) / 3, qx, qy;
                int c = classify(&mesh, 0, 20, 12, px, py, 1e-9);
                const mb_texel_sample *ts = texel(&a, x, y, s);
                if (c == 1) {
                    assert_int_equal(ts->triangle, 0);
                    interpolate(&mesh, ts, 20, 12, &qx, &qy);
                    assert_true(fabs(qx - px) < 1e-5 && fabs(qy - py) < 1e-5);
                }
            }
    free(a.samples);
    mb_mesh_free(&mesh);
}

static void test_uvs_outside_are_clipped(void **state)
{
    (void)state;
    const int W = 40, H = 30;
    /* Partly outside on three sides; under MB_UV_WRAP_CLIP a second triangle entirely right of
     * the atlas must not wrap into it (tests/bake_numerics.c covers the REPEAT default). */
    float uv[12] = {-0.6f, -0.31f, 1.45f, 0.27f, 0.33f, 1.62f,
                    1.21f, 0.1f, 1.83f, 0.2f, 1.5f, 0.9f};
    mb_mesh mesh;
    make_uv_mesh(&mesh, uv, 2);
    atlas a;
    rasterize_wrap(&mesh, W, H, 16, 1, MB_UV_WRAP_CLIP, &a);
    size_t inside = 0, outside = 0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const mb_texel_sample *ts = texel(&a, x, y, 0);
            assert_true(ts->triangle == 0 || ts->triangle == MB_NO_TRIANGLE);
            /* Clearly inside at the centre -> covered; a texel whose every corner is clearly
             * outside (more than a texel diagonal away from the centre) stays empty. */
            int c = classify(&mesh, 0, W, H, x + 0.5, y + 0.5, 0.75);
            if (c == 1) {
                inside++;
                assert_int_equal(ts->triangle, 0);
                double qx, qy;
                interpolate(&mesh, ts, W, H, &qx, &qy);
                assert_true(fabs(qx - (x + 0.5)) < 1e-5 && fabs(qy - (y + 0.5)) < 1e-5);
            } else if (c == -1) {
                outside++;
                assert_int_equal(ts->triangle, MB_NO_TRIANGLE);
            }
        }
    assert_true(inside > 100 && outside > 20);
    free(a.samples);

    /* Bins hold only tiles inside the atlas, and none for the triangle beyond u = 1; both count
     * as clipped. */
    mb_error err = {{0}};
    mb_raster_bins bins;
    assert_int_equal(mb_raster_bins_build_wrap(&mesh, W, H, 16, MB_UV_WRAP_CLIP, &bins, &err), MB_OK);
    assert_int_equal(bins.clipped_triangles, 2);
    for (int t = 0; t < bins.tiles_x * bins.tiles_y; ++t)
        for (uint32_t i = bins.offsets[t]; i < bins.offsets[t + 1]; ++i)
            assert_int_equal(bins.triangles[i], 0);
    mb_raster_bins_free(&bins);
    mb_mesh_free(&mesh);
}

/* ---------------------------------------------------------------- bins and tiles */

static void test_bins_span_tiles(void **state)
{
    (void)state;
    /* Triangle 1 spans texels x 5..40, y 3..20 at 64x64; tiles of 16 -> tile columns 0..2,
     * rows 0..1. Triangle 0 sits in tile (3, 3) only; triangle 2 has zero area. */
    float uv[18] = {50.5f / 64, 50.5f / 64, 60.5f / 64, 51.5f / 64, 55.5f / 64, 60.5f / 64,
                    5.5f / 64, 3.5f / 64, 40.5f / 64, 10.0f / 64, 20.0f / 64, 20.5f / 64,
                    0.1f, 0.1f, 0.2f, 0.2f, 0.3f, 0.3f};
    mb_mesh mesh;
    make_uv_mesh(&mesh, uv, 3);
    mb_error err = {{0}};
    mb_raster_bins bins;
    assert_int_equal(mb_raster_bins_build(&mesh, 64, 64, 16, &bins, &err), MB_OK);
    assert_int_equal(bins.tiles_x, 4);
    assert_int_equal(bins.tiles_y, 4);
    for (int t = 0; t < 16; ++t) {
        int tx = t % 4, ty = t / 4;
        int has[3] = {0, 0, 0};
        for (uint32_t i = bins.offsets[t]; i < bins.offsets[t + 1]; ++i) {
            assert_true(bins.triangles[i] < 3);
            has[bins.triangles[i]]++;
            if (i > bins.offsets[t])
                assert_true(bins.triangles[i] > bins.triangles[i - 1]);
        }
        assert_int_equal(has[0], tx == 3 && ty == 3);
        assert_int_equal(has[1], tx <= 2 && ty <= 1);
        assert_int_equal(has[2], 0);
    }
    /* Tile rectangles partition the atlas, the last ones clipped. */
    mb_raster_bins_free(&bins);
    assert_int_equal(mb_raster_bins_build(&mesh, 37, 20, 16, &bins, &err), MB_OK);
    assert_int_equal(bins.tiles_x, 3);
    assert_int_equal(bins.tiles_y, 2);
    int area = 0, x0, y0, w, h;
    for (int t = 0; t < 6; ++t) {
        mb_raster_tile_rect(&bins, t, &x0, &y0, &w, &h);
        assert_int_equal(x0, (t % 3) * 16);
        assert_int_equal(y0, (t / 3) * 16);
        area += w * h;
    }
    mb_raster_tile_rect(&bins, 5, &x0, &y0, &w, &h);
    assert_int_equal(w, 5);
    assert_int_equal(h, 4);
    assert_int_equal(area, 37 * 20);
    mb_raster_bins_free(&bins);
    mb_mesh_free(&mesh);
}

/* Deterministic pseudo-random triangle soup: overlaps, mirrored windings, slivers, tiny ones,
 * shared edges and a few partly outside [0, 1]. */
static void make_soup(mb_mesh *mesh, size_t count)
{
    float *uv = malloc(count * 6 * sizeof *uv);
    uint32_t h = 12345u;
    for (size_t i = 0; i < count * 6; ++i) {
        h = h * 1664525u + 1013904223u;
        uv[i] = (float)(h >> 8) / (float)(1 << 24) * 1.2f - 0.1f;
    }
    for (size_t t = 0; t < count; ++t) {
        float *q = uv + 6 * t;
        switch (t % 4) {
        case 1: /* small triangle near corner 0 */
            for (int c = 1; c < 3; ++c) {
                q[2 * c] = q[0] + 0.03f * (q[2 * c] - 0.5f);
                q[2 * c + 1] = q[1] + 0.03f * (q[2 * c + 1] - 0.5f);
            }
            break;
        case 2: /* sliver */
            q[4] = 0.5f * (q[0] + q[2]) + 1e-6f;
            q[5] = 0.5f * (q[1] + q[3]);
            break;
        case 3: /* shares an edge with the previous triangle */
            q[0] = q[-6]; q[1] = q[-5]; q[2] = q[-4]; q[3] = q[-3];
            break;
        }
    }
    make_uv_mesh(mesh, uv, count);
    free(uv);
}

static void test_tile_size_independence(void **state)
{
    (void)state;
    mb_mesh mesh;
    make_soup(&mesh, 60);
    for (int K = 1; K <= 2; ++K) {
        atlas ref;
        rasterize(&mesh, 101, 77, 64, K, &ref);
        assert_true(ref.covered > 1000);
        assert_true(ref.overlap > 100);
        static const int tiles[] = {16, 7, 1, 200};
        for (size_t i = 0; i < 4; ++i) {
            atlas a;
            rasterize(&mesh, 101, 77, tiles[i], K, &a);
            assert_int_equal(a.covered, ref.covered);
            assert_int_equal(a.overlap, ref.overlap);
            assert_memory_equal(a.samples, ref.samples, (size_t)101 * 77 * K * K * sizeof *a.samples);
            free(a.samples);
        }
        for (size_t i = 0; i < (size_t)101 * 77 * K * K; ++i)
            if (ref.samples[i].triangle != MB_NO_TRIANGLE)
                assert_bary_valid(&ref.samples[i]);
            else
                assert_true(ref.samples[i].bary[0] == 0 && ref.samples[i].bary[1] == 0 &&
                            ref.samples[i].bary[2] == 0);
        free(ref.samples);
    }
    mb_mesh_free(&mesh);
}

/* One texel rasterized alone (mb_raster_texel_points, what the footprint's refined texels use)
 * gets exactly what the whole tile's call gives it at the same offsets: on a soup of
 * overlapping triangles, every texel of two tiles, the fallback's slivers included. */
static void test_texel_points_match_tile(void **state)
{
    (void)state;
    mb_mesh mesh;
    make_soup(&mesh, 60);
    enum { W = 101, H = 77, TS = 16, N = 5 };
    const double offsets[N][2] = {{0.5, 0.5}, {0.0, 0.0}, {0.999, 0.25}, {0.125, 0.875}, {0.75, 0.0}};
    mb_raster_bins bins;
    mb_error err = {{0}};
    assert_int_equal(mb_raster_bins_build(&mesh, W, H, TS, &bins, &err), MB_OK);
    mb_texel_sample *tile = malloc((size_t)TS * TS * N * sizeof *tile), one[N];
    assert_non_null(tile);
    long covered = 0;
    for (int t = 12; t < 14; ++t) {
        int x0, y0, w, h;
        mb_raster_tile_rect(&bins, t, &x0, &y0, &w, &h);
        mb_raster_tile_points(&mesh, &bins, t, N, offsets, 0, tile, NULL);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                mb_raster_texel_points(&mesh, &bins, t, x0 + x, y0 + y, N, offsets, one);
                const mb_texel_sample *want = tile + ((size_t)y * (size_t)w + (size_t)x) * N;
                assert_memory_equal(one, want, sizeof one);
                covered += want[0].triangle != MB_NO_TRIANGLE;
            }
    }
    assert_true(covered > 100);
    free(tile);
    mb_raster_bins_free(&bins);
    mb_mesh_free(&mesh);
}

/* ---------------------------------------------------------------- uv overlap */

static void test_uv_overlap_fraction(void **state)
{
    (void)state;
    mb_error err = {{0}};
    double f = -1;
    /* Two identical stacked quads. */
    float stacked[24] = {0, 0, 1, 0, 1, 1, 0, 0, 1, 1, 0, 1,
                         0, 0, 1, 0, 1, 1, 0, 0, 1, 1, 0, 1};
    mb_mesh mesh;
    make_uv_mesh(&mesh, stacked, 4);
    assert_int_equal(mb_raster_uv_overlap(&mesh, 64, &f, &err), MB_OK);
    assert_true(f == 1.0);
    mb_mesh_free(&mesh);
    /* One quad split in two: no overlap. */
    make_quad(&mesh, 1, 1);
    assert_int_equal(mb_raster_uv_overlap(&mesh, 61, &f, &err), MB_OK);
    assert_true(f == 0.0);
    mb_mesh_free(&mesh);
    /* Strips [0, 0.5] and [0.25, 0.75]: a third of the covered texels overlap. */
    float strips[24] = {0, 0, 0.5f, 0, 0.5f, 1, 0, 0, 0.5f, 1, 0, 1,
                        0.25f, 0, 0.75f, 0, 0.75f, 1, 0.25f, 0, 0.75f, 1, 0.25f, 1};
    make_uv_mesh(&mesh, strips, 4);
    assert_int_equal(mb_raster_uv_overlap(&mesh, 64, &f, &err), MB_OK);
    assert_true(fabs(f - 1.0 / 3.0) < 1e-12);
    mb_mesh_free(&mesh);
}

static void test_errors(void **state)
{
    (void)state;
    mb_error err = {{0}};
    mb_mesh mesh;
    assert_int_equal(mb_mesh_alloc(&mesh, 3, 1, 0, 0, 0, &err), MB_OK);
    mb_raster_bins bins;
    assert_int_equal(mb_raster_bins_build(&mesh, 8, 8, 4, &bins, &err), MB_ERR_INPUT);
    assert_true(strlen(err.message) > 0);
    double f;
    assert_int_equal(mb_raster_uv_overlap(&mesh, 8, &f, &err), MB_ERR_INPUT);
    mb_mesh_free(&mesh);
    make_quad(&mesh, 1, 0);
    assert_int_equal(mb_raster_bins_build(&mesh, 0, 8, 4, &bins, &err), MB_ERR_USAGE);
    assert_int_equal(mb_raster_bins_build(&mesh, 8, 8, 0, &bins, &err), MB_ERR_USAGE);
    assert_int_equal(mb_raster_uv_overlap(&mesh, -3, &f, &err), MB_ERR_USAGE);
    /* Non-finite UVs are skipped, not rasterized. */
    mesh.uvs[0] = NAN;
    atlas a;
    rasterize(&mesh, 8, 8, 4, 1, &a);
    for (int i = 0; i < 64; ++i)
        assert_true(a.samples[i].triangle == 1 || a.samples[i].triangle == MB_NO_TRIANGLE);
    free(a.samples);
    mb_mesh_free(&mesh);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_quad_covers_every_texel_once),
        cmocka_unit_test(test_diagonal_through_texel_centres),
        cmocka_unit_test(test_top_left_rule_as_documented),
        cmocka_unit_test(test_fan_around_vertex_on_texel_centre),
        cmocka_unit_test(test_jittered_grid_is_watertight),
        cmocka_unit_test(test_mirrored_winding_rasterizes_identically),
        cmocka_unit_test(test_overlap_lowest_index_wins),
        cmocka_unit_test(test_sliver_gets_texels),
        cmocka_unit_test(test_zero_area_emits_nothing),
        cmocka_unit_test(test_barycentrics_reproduce_position),
        cmocka_unit_test(test_supersample_sub_position_order),
        cmocka_unit_test(test_uvs_outside_are_clipped),
        cmocka_unit_test(test_bins_span_tiles),
        cmocka_unit_test(test_tile_size_independence),
        cmocka_unit_test(test_texel_points_match_tile),
        cmocka_unit_test(test_uv_overlap_fraction),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
