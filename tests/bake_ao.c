/* bake_ao.c - the AO bake against analytic answers, invariances and determinism.
 *
 * Tolerances: tests/ao_expect.h (per texel 5 sigma, focus texels 4 sigma, the map's mean
 * 4 sigma of the mean, plus small stated allowances). Scale and placement invariance, back
 * faces, cages and the hostile fixtures are in tests/bake_numerics.c.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "bake/raster.h"
#include "fixtures/fixtures.h"
#include "maskbake.h"
#include "tests/ao_expect.h"
#include "tests/test_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ------------------------------------------------------------------ the well */

static void test_well_matches_analytic(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    ao_well w = {1.0, 1.0, 0.7};
    mb_test_check(mb_fixture_well(w.r, w.h, 128, &low, &high, &err), &err);
    mb_bake_options o = ao_small_options(32, 1024);
    mb_bake_result res;
    ao_bake(&low, &high, &o, &res);
    assert_int_equal(res.stats.miss_texels, 0);
    assert_int_equal(res.stats.covered_texels, 32 * 32);
    assert_int_equal(res.stats.rays_ao, (uint64_t)32 * 32 * 1024);
    ao_compare_map(&res, 1024, ao_well_exact, &w, ao_well_focus, 4, "well");
    mb_bake_result_free(&res);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* ------------------------------------------------------------------ the trench */

typedef struct trench_ctx { double w, h; } trench_ctx;

static double trench_exact(const void *ctx, double u, double v)
{
    (void)v;
    const trench_ctx *t = ctx;
    return mb_fixture_trench_ao(t->w, t->h, (u - 0.5) * 0.9 * t->w); /* u = x / (0.9 w) + 0.5 */
}

static void test_trench_matches_analytic(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    trench_ctx t = {1.0, 0.8};
    mb_test_check(mb_fixture_trench(t.w, t.h, 100 * t.w, &low, &high, &err), &err);
    mb_bake_options o = ao_small_options(32, 1024);
    mb_bake_result res;
    ao_bake(&low, &high, &o, &res);
    assert_int_equal(res.stats.miss_texels, 0);
    static const double focus[][2] = {{0.5, 0.5}, {0.05, 0.5}, {0.95, 0.2}, {0.3, 0.8}};
    ao_compare_map(&res, 1024, trench_exact, &t, focus, 4, "trench");
    mb_bake_result_free(&res);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* ------------------------------------------------------------------ exact cases */

/* Nothing above an open plane: every covered texel is exactly 1 (no acne from the coplanar
 * low poly, nor from a floor lying in the plane itself). */
static void test_open_plane_is_exactly_one(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_plane(4, &low, &high, &err), &err);
    for (int floor = 0; floor < 2; ++floor) {
        mb_bake_options o = ao_small_options(48, 64);
        o.ao_distance = 0; /* the default distance */
        o.floor = floor;
        mb_bake_result res;
        ao_bake(&low, &high, &o, &res);
        assert_int_equal(res.stats.miss_texels, 0);
        assert_int_equal(res.stats.covered_texels, 48 * 48);
        for (size_t i = 0; i < 48 * 48; ++i)
            if (res.signals[MB_SIG_AO][i] != 1.0f)
                fail_msg("floor %d: texel %zu: AO %.9g, not exactly 1", floor, i, res.signals[MB_SIG_AO][i]);
        mb_bake_result_free(&res);
    }
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* A floor under a parallel ceiling at height h with AO distance d: V = min(1, (h/d)^2). */
static void test_ao_distance_under_ceiling(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_plane(2, &low, &high, &err), &err);
    mb_mesh_free(&high);
    /* high: the plane [-1, 1]^2 at y = 0 facing up, a ceiling [-3, 3]^2 at y = h facing down;
     * rays of length d <= 2h reach at most sqrt(d^2 - h^2) < 2 sideways: the ceiling's edges are
     * out of reach. */
    const double h = 0.5;
    mb_test_check(mb_mesh_alloc(&high, 8, 4, 0, 0, 0, &err), &err);
    const double pos[24] = {-1, 0, -1, -1, 0, 1, 1, 0, 1, 1, 0, -1,
                            -3, h, -3, 3, h, -3, 3, h, 3, -3, h, 3};
    const uint32_t idx[12] = {0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7};
    memcpy(high.positions, pos, sizeof pos);
    memcpy(high.indices, idx, sizeof idx);
    const double d_values[2] = {0.4, 0.8}; /* V = 1 (ceiling out of reach), V = 0.390625 */
    for (int k = 0; k < 2; ++k) {
        mb_bake_options o = ao_small_options(32, 512);
        o.ao_distance = d_values[k];
        mb_bake_result res;
        ao_bake(&low, &high, &o, &res);
        double e = fmin(1.0, (h / d_values[k]) * (h / d_values[k]));
        double sum = 0;
        int n = 0;
        for (size_t i = 0; i < 32 * 32; ++i) {
            if (!res.coverage[i] || res.miss[i])
                continue;
            float a = res.signals[MB_SIG_AO][i];
            if (e == 1.0)
                assert_true(a == 1.0f);
            else if (fabs(a - e) > 5 * ao_sigma(e, 512) + AO_TEXEL_ALLOWANCE)
                fail_msg("d %g: texel %zu: AO %.4f, exact %.4f", d_values[k], i, a, e);
            sum += a;
            ++n;
        }
        assert_int_equal(n, 32 * 32);
        assert_true(fabs(sum / n - e) <= 4 * ao_sigma(e, 512) / sqrt(n) + AO_MEAN_ALLOWANCE);
        mb_bake_result_free(&res);
    }
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* --floor: a ceiling facing down at height h over the high poly's lowest point; with AO distance
 * d = 2h the floor below it leaves V = (h/d)^2 = 1/4, without the floor nothing occludes. */
static void test_floor_occludes(void **state)
{
    (void)state;
    const double h = 0.5;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_plane(2, &low, NULL, &err), &err);
    const double flip[9] = {1, 0, 0, 0, -1, 0, 0, 0, -1}, up[3] = {0, h, 0};
    mb_mesh_transform(&low, 1.0, flip, up);
    /* high: the same ceiling plus a small triangle at y = 0 far out of reach, which puts the
     * high poly's lowest y (the floor's height) at 0. */
    mb_test_check(mb_mesh_alloc(&high, 7, 3, 0, 0, 0, &err), &err);
    const double pos[21] = {-1, h, -1, 1, h, -1, 1, h, 1, -1, h, 1, 50, 0, 0, 50, 0, 1, 51, 0, 0};
    const uint32_t idx[9] = {0, 1, 2, 0, 2, 3, 4, 5, 6};
    memcpy(high.positions, pos, sizeof pos);
    memcpy(high.indices, idx, sizeof idx);
    for (int floor = 0; floor < 2; ++floor) {
        mb_bake_options o = ao_small_options(32, 512);
        o.ao_distance = 2 * h;
        o.floor = floor;
        mb_bake_result res;
        ao_bake(&low, &high, &o, &res);
        assert_int_equal(res.stats.miss_texels, 0);
        assert_int_equal(res.stats.covered_texels, 32 * 32);
        double e = floor ? 0.25 : 1.0, sum = 0;
        for (size_t i = 0; i < 32 * 32; ++i) {
            float a = res.signals[MB_SIG_AO][i];
            if (!floor)
                assert_true(a == 1.0f);
            else if (fabs(a - e) > 5 * ao_sigma(e, 512) + AO_TEXEL_ALLOWANCE)
                fail_msg("texel %zu: AO %.4f over the floor, exact %.4f", i, a, e);
            sum += a;
        }
        assert_true(fabs(sum / (32 * 32) - e) <= 4 * ao_sigma(e, 512) / 32 + AO_MEAN_ALLOWANCE);
        mb_bake_result_free(&res);
    }
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* ------------------------------------------------------------------ seams */

/* Is UV point (u, v) strictly inside some low-poly UV triangle (by a margin)? */
static int inside_some_chart(const mb_mesh *m, double u, double v)
{
    for (size_t t = 0; t < m->triangle_count; ++t) {
        const float *q = m->uvs + 6 * t;
        double ax = q[0], ay = q[1], bx = q[2], by = q[3], cx = q[4], cy = q[5];
        double area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
        if (area == 0)
            continue;
        double l0 = ((bx - u) * (cy - v) - (by - v) * (cx - u)) / area;
        double l1 = ((cx - u) * (ay - v) - (cy - v) * (ax - u)) / area;
        double l2 = 1 - l0 - l1;
        if (l0 > 1e-4 && l1 > 1e-4 && l2 > 1e-4)
            return 1;
    }
    return 0;
}

/* Hard edges and UV seams: the welded normals keep the projection closed (no misses), every
 * texel inside a chart is covered, and the convex cube's AO is exactly 1. */
static void test_seam_cube_no_gaps(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_seam_cube(&low, &high, &err), &err);
    mb_bake_options o = ao_small_options(64, 16);
    o.ao_distance = 0;
    mb_bake_result res;
    ao_bake(&low, &high, &o, &res);
    assert_int_equal(res.stats.miss_texels, 0);
    int inside = 0;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            size_t i = (size_t)y * 64 + x;
            if (inside_some_chart(&low, (x + 0.5) / 64, (y + 0.5) / 64)) {
                ++inside;
                if (!res.coverage[i])
                    fail_msg("texel (%d, %d) inside a chart but not covered", x, y);
            }
            if (res.coverage[i] && res.signals[MB_SIG_AO][i] != 1.0f)
                fail_msg("texel (%d, %d): AO %.6f on a convex cube, expected exactly 1", x, y,
                         res.signals[MB_SIG_AO][i]);
        }
    assert_true(inside > 64 * 64 / 4);
    mb_bake_result_free(&res);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* The hard plane (fixtures.h): slivers of aspect 1e6, zero-area triangles in 3D and in UV, a
 * duplicated face, mirrored and overlapping UV islands, low == high (coplanar). Everything
 * covered must be finite and exactly 1 (nothing occludes a plane: no acne from coplanar
 * surfaces or slivers), the overlap must be counted, and 1 vs 2 threads give the same bits. */
static void test_hard_plane_is_stable(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_hard_plane(&low, &high, &err), &err);
    mb_bake_result res[2];
    for (int t = 0; t < 2; ++t) {
        mb_bake_options o = ao_small_options(96, 32);
        o.ao_distance = 0;
        o.padding = 4;
        o.threads = t + 1;
        ao_bake(&low, &high, &o, &res[t]);
    }
    const float *ao = res[0].signals[MB_SIG_AO];
    assert_true(res[0].stats.covered_texels > 96 * 96 / 2);
    assert_true(res[0].stats.overlap_texels > 0);
    assert_int_equal(res[0].stats.miss_texels, 0);
    for (size_t i = 0; i < 96 * 96; ++i) {
        if (!isfinite(ao[i]))
            fail_msg("texel %zu: AO %g is not finite", i, ao[i]);
        if (res[0].coverage[i] && ao[i] != 1.0f)
            fail_msg("texel %zu: AO %.9g on an open plane, expected exactly 1", i, ao[i]);
    }
    assert_memory_equal(ao, res[1].signals[MB_SIG_AO], 96 * 96 * sizeof(float));
    assert_memory_equal(res[0].coverage, res[1].coverage, 96 * 96);
    mb_bake_result_free(&res[0]);
    mb_bake_result_free(&res[1]);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* ------------------------------------------------------------------ determinism and planning */

static void test_deterministic_across_threads_and_tiles(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_well(1.0, 1.5, 64, &low, &high, &err), &err);
    const struct { int threads, tile, supersample; } runs[] = {{1, 64, 1}, {2, 64, 1}, {2, 16, 1},
                                                               {1, 7, 1}, {1, 64, 2}, {2, 16, 2}};
    mb_bake_result ref[2];
    for (size_t k = 0; k < sizeof runs / sizeof runs[0]; ++k) {
        mb_bake_options o = ao_small_options(40, 32);
        o.threads = runs[k].threads;
        o.tile_size = runs[k].tile;
        o.supersample = runs[k].supersample;
        o.padding = 4;
        mb_bake_result res;
        ao_bake(&low, &high, &o, &res);
        mb_bake_result *r0 = &ref[runs[k].supersample - 1];
        if (k == 0 || k == 4) {
            *r0 = res;
            continue;
        }
        size_t n = (size_t)40 * 40;
        if (memcmp(res.signals[MB_SIG_AO], r0->signals[MB_SIG_AO], n * sizeof(float)) != 0)
            fail_msg("run %zu (threads %d, tile %d): AO differs from the reference bake", k,
                     runs[k].threads, runs[k].tile);
        assert_memory_equal(res.coverage, r0->coverage, n);
        assert_memory_equal(res.miss, r0->miss, n);
        assert_int_equal(res.stats.rays_ao, r0->stats.rays_ao);
        assert_int_equal(res.stats.covered_texels, r0->stats.covered_texels);
        mb_bake_result_free(&res);
    }
    /* A different seed gives a different stream (the comparison above could otherwise pass
     * with a constant map). */
    mb_bake_options o = ao_small_options(40, 32);
    o.seed = ao_test_seed() + 1;
    o.padding = 4;
    mb_bake_result other;
    ao_bake(&low, &high, &o, &other);
    assert_true(memcmp(other.signals[MB_SIG_AO], ref[0].signals[MB_SIG_AO], 40 * 40 * sizeof(float)) != 0);
    mb_bake_result_free(&other);
    mb_bake_result_free(&ref[0]);
    mb_bake_result_free(&ref[1]);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* The supersampling ray budget: samples spread over K*K sub-positions, at least one each. */
static void test_supersample_ray_budget(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_well(1.0, 1.0, 32, &low, &high, &err), &err);
    const struct { int k, samples; uint64_t per_texel; } cases[] = {{2, 64, 64}, {3, 64, 64}, {3, 4, 9}, {1, 7, 7}};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; ++c) {
        mb_bake_options o = ao_small_options(16, cases[c].samples);
        o.supersample = cases[c].k;
        mb_bake_result res;
        ao_bake(&low, &high, &o, &res);
        /* The low square covers the whole UV square: every sub-position is covered and hits. */
        assert_int_equal(res.stats.covered_texels, 16 * 16);
        assert_int_equal(res.stats.rays_ao, 16 * 16 * cases[c].per_texel);
        assert_int_equal(res.stats.rays_projection, (uint64_t)16 * 16 * cases[c].k * cases[c].k); /* one a sample */
        mb_bake_result_free(&res);
    }
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* Nothing to bake (a constant AO in the front end: no signal requested) traces no ray at all,
 * needs no high poly and builds no scene; the coverage is still rasterized. */
static void test_constant_ao_traces_nothing(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_well(1.0, 1.0, 32, &low, &high, &err), &err);
    mb_bake_options o = ao_small_options(32, 64);
    o.signals_given = 1;
    o.signals = 0;
    for (int with_high = 0; with_high < 2; ++with_high) {
        mb_bake_result res;
        ao_bake(&low, with_high ? &high : NULL, &o, &res);
        assert_int_equal(res.stats.rays_ao, 0);
        assert_int_equal(res.stats.rays_projection, 0);
        assert_int_equal(res.stats.miss_texels, 0);
        assert_int_equal(res.stats.covered_texels, 32 * 32);
        assert_int_equal(res.stats.scene_built, 0);
        assert_int_equal(res.stats.pass_count, 0);
        for (int s = 0; s < MB_SIG_COUNT; ++s)
            assert_null(res.signals[s]);
        mb_bake_result_free(&res);
    }
    /* Baked AO is the default, and a bad option is a usage error, not a crash. */
    mb_bake_options bad = ao_small_options(32, 64);
    bad.ray_back = -1;
    mb_bake_result res;
    assert_int_equal(mb_bake(&low, &high, &bad, &res, &err), MB_ERR_USAGE);
    assert_true(strlen(err.message) > 0);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* An explicit cage that matches the low poly pushed outward projects like the normal search;
 * a cage with another topology is refused. */
static void test_cage(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0}, cage = {0};
    mb_error err = {{0}};
    ao_well w = {1.0, 1.0, 0.7};
    mb_test_check(mb_fixture_well(w.r, w.h, 128, &low, &high, &err), &err);
    mb_test_check(mb_mesh_copy(&low, &cage, &err), &err);
    const double up[3] = {0, 0.2, 0};
    mb_mesh_transform(&cage, 1.0, NULL, up);
    mb_bake_options o = ao_small_options(32, 256);
    o.cage = &cage;
    mb_bake_result res;
    ao_bake(&low, &high, &o, &res);
    assert_int_equal(res.stats.miss_texels, 0);
    assert_int_equal(res.stats.rays_projection, 32 * 32); /* one ray per sample with a cage */
    ao_compare_map(&res, 256, ao_well_exact, &w, ao_well_focus, 4, "well with cage");
    mb_bake_result_free(&res);
    mb_mesh_free(&cage);
    mb_test_check(mb_fixture_plane(3, &cage, NULL, &err), &err);
    assert_int_equal(mb_bake(&low, &high, &o, &res, &err), MB_ERR_INPUT);
    mb_mesh_free(&cage);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_open_plane_is_exactly_one),
        cmocka_unit_test(test_well_matches_analytic),
        cmocka_unit_test(test_trench_matches_analytic),
        cmocka_unit_test(test_ao_distance_under_ceiling),
        cmocka_unit_test(test_floor_occludes),
        cmocka_unit_test(test_seam_cube_no_gaps),
        cmocka_unit_test(test_hard_plane_is_stable),
        cmocka_unit_test(test_deterministic_across_threads_and_tiles),
        cmocka_unit_test(test_supersample_ray_budget),
        cmocka_unit_test(test_constant_ao_traces_nothing),
        cmocka_unit_test(test_cage),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
