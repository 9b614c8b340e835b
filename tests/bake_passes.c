/* bake_passes.c - each derived signal against an exact or analytic answer: normal variance and
 * filtered smoothness, curvature and cavity, vertex colours, high and low materials, and the
 * tangent-space normal; plus determinism of every signal across threads and tile sizes.
 *
 * Texel (i, j) of a W x W map of the plane fixtures samples its centre, which lies at
 * x = 2 (i + .5) / W - 1, z = 2 (j + .5) / W - 1 (u = (x + 1) / 2, v = (z + 1) / 2). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "bake/project.h"
#include "bake/raster.h"
#include "bake/scene.h"
#include "fixtures/fixtures.h"
#include "maskbake.h"
#include "mesh/curvature.h"
#include "mesh/tangents.h"
#include "test_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define BIT MB_SIGNAL_BIT

static mb_bake_options options(int size, mb_signal_set signals)
{
    mb_bake_options o = mb_test_bake_options(size, 4);
    o.signals_given = 1;
    o.signals = signals;
    return o;
}

static void bake(const mb_mesh *low, const mb_mesh *high, const mb_bake_options *o, mb_bake_result *res)
{
    mb_error err = {{0}};
    mb_test_check(mb_bake(low, high, o, res, &err), &err);
}

static int valid(const mb_bake_result *r, size_t i) { return r->coverage[i] && !r->miss[i]; }

/* ---------------------------------------------------------------- normal variance */

/* The conversion docs/how-a-bake-works.md states (HDRP's): added alpha^2 = min(1, 2 / (4 kappa)), kappa from the
 * mean normal length l; smoothness = 1 - (min(1, (1 - base)^4 + added))^(1/4). */
static double added_alpha2(double l)
{
    if (l >= 1)
        return 0;
    double kappa = (3 * l - l * l * l) / (1 - l * l);
    return fmin(1.0, 2.0 / (4.0 * kappa));
}

static double filtered(double base, double added)
{
    double a2 = pow(1.0 - base, 4) + added;
    return 1.0 - pow(fmin(a2, 1.0), 0.25);
}

/* A flat high poly gives the base smoothness exactly (and no variance) at every resolution and
 * supersampling, from the option, from the hit's material, and 0.5 without either. */
static void test_flat_gives_base_exactly(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0}, mlow = {0}, mhigh = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_plane(8, &low, &high, &err), &err);
    mb_test_check(mb_fixture_two_materials(&mlow, &mhigh, &err), &err);
    static const int sizes[] = {7, 32, 100};
    static const int ks[] = {1, 2, 4};
    for (size_t si = 0; si < 3; ++si)
        for (size_t ki = 0; ki < 3; ++ki) {
            const int W = sizes[si];
            mb_bake_options o = options(W, BIT(MB_SIG_NORMAL_VARIANCE) | BIT(MB_SIG_FILTERED_SMOOTHNESS));
            o.supersample = ks[ki];
            for (int mode = 0; mode < 3; ++mode) {
                /* 0: the option; 1: nothing (0.5); 2: the two materials' 1 - roughness */
                o.has_base_smoothness = mode == 0;
                o.base_smoothness = 0.7f;
                mb_bake_result res;
                bake(mode == 2 ? &mlow : &low, mode == 2 ? &mhigh : &high, &o, &res);
                size_t checked = 0;
                for (int j = 0; j < W; ++j)
                    for (int i = 0; i < W; ++i) {
                        size_t t = (size_t)j * W + i;
                        assert_true(valid(&res, t));
                        float want = mode == 0 ? 0.7f : 0.5f;
                        if (mode == 2) {
                            /* Texels wholly on one side of x = 0 (all their footprint samples). */
                            double x0 = 2.0 * i / W - 1, x1 = 2.0 * (i + 1) / W - 1;
                            if (x0 < 0 && x1 > 0)
                                continue;
                            want = (float)(1.0 - (x1 <= 0 ? 0.25f : 0.75f));
                        }
                        if (res.signals[MB_SIG_FILTERED_SMOOTHNESS][t] != want ||
                            res.signals[MB_SIG_NORMAL_VARIANCE][t] != 0.0f)
                            fail_msg("W=%d K=%d mode %d texel (%d, %d): smoothness %.9g (want %.9g), variance %g", W,
                                     ks[ki], mode, i, j, (double)res.signals[MB_SIG_FILTERED_SMOOTHNESS][t],
                                     (double)want, (double)res.signals[MB_SIG_NORMAL_VARIANCE][t]);
                        ++checked;
                    }
                assert_true(checked >= (size_t)(W * (W - 1)));
                mb_bake_result_free(&res);
            }
        }
    mb_mesh_free(&low), mb_mesh_free(&high), mb_mesh_free(&mlow), mb_mesh_free(&mhigh);
}

/* Facets of slope +-s finer than a texel (a triangle wave, 2.5 periods a texel at W = 32, 5 at
 * W = 16): a texel holds 5 facets at W = 32 (3 of one slope, 2 of the other) and 10 at W = 16 (5
 * and 5), so the exact mean normal has length sqrt(n_y^2 + (n_x / 5)^2) at W = 32 and n_y =
 * 1 / sqrt(1 + s^2) at W = 16. The default footprint estimates the split: every texel spreads,
 * so each takes MB_FOOTPRINT_SAMPLES_REFINED positions, every texel within FACET_TEXEL of the
 * exact smoothness and the map's mean within FACET_MEAN. Measured: the worst texel 0.0008 (slope
 * 2, W = 32, l = 0.45), every mean within 5e-5 (32 positions everywhere, the default before
 * the refinement, with l^2 corrected for the scatter of independent positions: 0.0174 and
 * -0.0142). The footprint does not depend on K: K = 4 gives the same bits, and its rays are the
 * footprint's, none of normal-variance's own. */
#define FACET_TEXEL 0.004
#define FACET_MEAN 0.001
static void test_fine_facets_give_analytic_drop(void **state)
{
    (void)state;
    static const double slopes[] = {0.25, 0.5, 1.0, 2.0};
    const double base = 0.8;
    for (size_t si = 0; si < sizeof slopes / sizeof slopes[0]; ++si) {
        const double s = slopes[si];
        mb_mesh low = {0}, high = {0};
        mb_error err = {{0}};
        mb_test_check(mb_fixture_corrugated(s, 2.0 / (2.5 * 32), 0, &low, &high, &err), &err);
        for (int W = 16; W <= 32; W *= 2) {
            const double nx = s / sqrt(1.0 + s * s), ny = 1.0 / sqrt(1.0 + s * s);
            const double l = W == 32 ? sqrt(ny * ny + nx * nx / 25.0) : ny;
            const double added = added_alpha2(l), want = filtered(base, added);
            mb_bake_options o = options(W, BIT(MB_SIG_NORMAL_VARIANCE) | BIT(MB_SIG_FILTERED_SMOOTHNESS));
            o.has_base_smoothness = 1;
            o.base_smoothness = (float)base;
            o.ray_front = o.ray_back = 0.5;
            mb_bake_result res, res4;
            bake(&low, &high, &o, &res);
            o.supersample = 4;
            bake(&low, &high, &o, &res4);
            const size_t n = (size_t)W * W;
            double worst = 0, mean = 0;
            for (size_t t = 0; t < n; ++t) {
                assert_true(valid(&res, t));
                const double e = res.signals[MB_SIG_FILTERED_SMOOTHNESS][t] - want;
                worst = fmax(worst, fabs(e));
                mean += e / n;
            }
            print_message("slope %g W=%d: smoothness exact %.4f, worst texel error %.4f, mean error %+.4f\n", s, W,
                          want, worst, mean);
            if (worst > FACET_TEXEL || fabs(mean) > FACET_MEAN)
                fail_msg("slope %g W=%d: worst texel error %.4f, mean error %.4f", s, W, worst, mean);
            assert_true(want < base - 0.01);
            assert_memory_equal(res.signals[MB_SIG_NORMAL_VARIANCE], res4.signals[MB_SIG_NORMAL_VARIANCE],
                                n * sizeof(float));
            assert_memory_equal(res.signals[MB_SIG_FILTERED_SMOOTHNESS], res4.signals[MB_SIG_FILTERED_SMOOTHNESS],
                                n * sizeof(float));
            assert_int_equal(res.stats.pass_count, 2);
            assert_string_equal(res.stats.passes[0].name, "footprint");
            /* every texel spreads, so each takes the refined count */
            assert_int_equal(res.stats.passes[0].rays, (uint64_t)MB_FOOTPRINT_SAMPLES_REFINED * n);
            assert_string_equal(res.stats.passes[1].name, "normal-variance");
            assert_int_equal(res.stats.passes[1].rays, 0);
            assert_int_equal(res4.stats.pass_count, 2);
            assert_int_equal(res4.stats.passes[0].rays, res.stats.passes[0].rays);
            mb_bake_result_free(&res);
            mb_bake_result_free(&res4);
        }
        mb_mesh_free(&low), mb_mesh_free(&high);
    }
}

/* A smooth corrugation (wavelength 0.5, slope 0.5) spans more of its normals in a larger texel:
 * the mean variance at 16 x 16 (a quarter wavelength a texel) must exceed that at 64 x 64 (a
 * sixteenth) several times (for small footprints the variance grows with the footprint's width
 * squared, 16x for 4x the width; the slope's bounded range makes it less; asserted 8x), and the
 * smoothness must fall. */
static void test_drop_grows_as_resolution_falls(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_corrugated(0.5, 0.5, 1, &low, &high, &err), &err);
    double mean_v[2], mean_s[2];
    static const int sizes[2] = {64, 16};
    for (int k = 0; k < 2; ++k) {
        mb_bake_options o = options(sizes[k], BIT(MB_SIG_NORMAL_VARIANCE) | BIT(MB_SIG_FILTERED_SMOOTHNESS));
        o.has_base_smoothness = 1;
        o.base_smoothness = 0.9f;
        o.ray_front = o.ray_back = 0.5;
        mb_bake_result res;
        bake(&low, &high, &o, &res);
        const size_t n = (size_t)sizes[k] * sizes[k];
        double sv = 0, ss = 0;
        for (size_t t = 0; t < n; ++t) {
            assert_true(valid(&res, t));
            sv += res.signals[MB_SIG_NORMAL_VARIANCE][t];
            ss += res.signals[MB_SIG_FILTERED_SMOOTHNESS][t];
        }
        mean_v[k] = sv / n, mean_s[k] = ss / n;
        mb_bake_result_free(&res);
    }
    print_message("mean variance %.6f at 64, %.6f at 16; smoothness %.4f, %.4f\n", mean_v[0], mean_v[1], mean_s[0],
                  mean_s[1]);
    assert_true(mean_v[0] > 0);
    assert_true(mean_v[1] > 8 * mean_v[0]);
    assert_true(mean_s[1] < mean_s[0] - 0.01);
    assert_true(mean_s[0] < 0.9);
    mb_mesh_free(&low), mb_mesh_free(&high);
}

/* ---------------------------------------------------------------- curvature */

/* Cotangent mean curvature of a sphere of radius r is 1/r at every vertex (a geodesic sphere of
 * 5120 triangles: within 1e-5 relative, asserted 1e-4), -1/r with the winding flipped (concave
 * seen from its normals), and exactly 0 on a plane. The mixed areas tile the surface, and the
 * signal's scale (the 90th percentile of |H|) is 1/r. */
static void test_raw_curvature(void **state)
{
    (void)state;
    mb_error err = {{0}};
    static const double radii[] = {2.5, 1e-3, 1e3};
    for (size_t ri = 0; ri < 3; ++ri) {
        const double r = radii[ri];
        mb_mesh sphere = {0};
        mb_test_check(mb_fixture_geosphere(16, r, &sphere, &err), &err);
        float *h = malloc(sphere.vertex_count * sizeof *h);
        double *area = malloc(sphere.vertex_count * sizeof *area);
        for (int flip = 0; flip < 2; ++flip) {
            if (flip)
                for (size_t t = 0; t < sphere.triangle_count; ++t) {
                    uint32_t tmp = sphere.indices[3 * t + 1];
                    sphere.indices[3 * t + 1] = sphere.indices[3 * t + 2];
                    sphere.indices[3 * t + 2] = tmp;
                }
            mb_test_check(mb_mesh_mean_curvature(&sphere, h, area, &err), &err);
            double worst = 0, total_area = 0, surface = 0;
            for (size_t v = 0; v < sphere.vertex_count; ++v) {
                worst = fmax(worst, fabs(h[v] * r - (flip ? -1.0 : 1.0)));
                total_area += area[v];
            }
            for (size_t t = 0; t < sphere.triangle_count; ++t) {
                const double *p0 = sphere.positions + 3 * (size_t)sphere.indices[3 * t];
                const double *p1 = sphere.positions + 3 * (size_t)sphere.indices[3 * t + 1];
                const double *p2 = sphere.positions + 3 * (size_t)sphere.indices[3 * t + 2];
                double e1[3], e2[3];
                for (int c = 0; c < 3; ++c)
                    e1[c] = p1[c] - p0[c], e2[c] = p2[c] - p0[c];
                surface += 0.5 * sqrt(pow(e1[1] * e2[2] - e1[2] * e2[1], 2) + pow(e1[2] * e2[0] - e1[0] * e2[2], 2) +
                                      pow(e1[0] * e2[1] - e1[1] * e2[0], 2));
            }
            if (worst > 1e-4)
                fail_msg("r=%g flip %d: worst |H r -+ 1| = %g", r, flip, worst);
            assert_true(fabs(total_area / surface - 1) < 1e-9);
            double scale = mb_curvature_scale(h, area, sphere.vertex_count);
            assert_true(fabs(scale * r - 1) < 1e-4);
        }
        free(h), free(area);
        mb_mesh_free(&sphere);
    }
    mb_mesh plane = {0};
    mb_test_check(mb_fixture_plane(16, NULL, &plane, &err), &err);
    float *h = malloc(plane.vertex_count * sizeof *h);
    double *area = malloc(plane.vertex_count * sizeof *area);
    mb_test_check(mb_mesh_mean_curvature(&plane, h, area, &err), &err);
    for (size_t v = 0; v < plane.vertex_count; ++v)
        assert_true(h[v] == 0.0f);
    assert_true(mb_curvature_scale(h, area, plane.vertex_count) == 0.0);
    free(h), free(area);
    mb_mesh_free(&plane);
}

/* Baked: a plane gives 0.5 and no cavity exactly; a sphere (every H within 1e-4 of the scale)
 * is convex all over: curvature within 1e-4 of 1, cavity exactly 0. */
static void test_curvature_map_plane_and_sphere(void **state)
{
    (void)state;
    mb_error err = {{0}};
    mb_mesh low = {0}, high = {0};
    mb_test_check(mb_fixture_plane(8, &low, &high, &err), &err);
    mb_bake_options o = options(16, BIT(MB_SIG_CURVATURE) | BIT(MB_SIG_CAVITY));
    mb_bake_result res;
    bake(&low, &high, &o, &res);
    for (size_t t = 0; t < 256; ++t) {
        assert_true(valid(&res, t));
        assert_true(res.signals[MB_SIG_CURVATURE][t] == 0.5f);
        assert_true(res.signals[MB_SIG_CAVITY][t] == 0.0f);
    }
    assert_int_equal(res.stats.rays_ao, 0);
    mb_bake_result_free(&res);
    mb_mesh_free(&low), mb_mesh_free(&high);

    mb_test_check(mb_fixture_spheres(1000, 0.0, &low, NULL, &err), &err);
    mb_test_check(mb_fixture_geosphere(16, 1.02, &high, &err), &err);
    o = options(64, BIT(MB_SIG_CURVATURE) | BIT(MB_SIG_CAVITY));
    bake(&low, &high, &o, &res);
    size_t count = 0;
    for (size_t t = 0; t < 64 * 64; ++t) {
        if (!valid(&res, t))
            continue;
        ++count;
        if (!(res.signals[MB_SIG_CURVATURE][t] > 0.9999f) || res.signals[MB_SIG_CAVITY][t] != 0.0f)
            fail_msg("sphere texel %zu: curvature %g, cavity %g", t, (double)res.signals[MB_SIG_CURVATURE][t],
                     (double)res.signals[MB_SIG_CAVITY][t]);
    }
    assert_true(count > 64 * 64 / 2);
    mb_bake_result_free(&res);
    mb_mesh_free(&low), mb_mesh_free(&high);
}

/* The same sculpt at 1e-3 and 1e3 units gives the same curvature and cavity maps as at 1
 * (scale-free normalisation; distances are relative by default). Tolerance 1e-4: float rounding
 * of the scaled positions moves hits by about 1e-7 of the model. */
static void test_curvature_is_scale_free(void **state)
{
    (void)state;
    mb_error err = {{0}};
    mb_bake_result ref;
    static const double scales[] = {1.0, 1e-3, 1e3};
    for (size_t si = 0; si < 3; ++si) {
        mb_mesh low = {0}, high = {0};
        mb_test_check(mb_fixture_sculpt(20000, &low, &high, &err), &err);
        mb_mesh_transform(&low, scales[si], NULL, NULL);
        mb_mesh_transform(&high, scales[si], NULL, NULL);
        mb_bake_options o = options(48, BIT(MB_SIG_CURVATURE) | BIT(MB_SIG_CAVITY));
        mb_bake_result res;
        bake(&low, &high, &o, &res);
        if (si == 0) {
            ref = res;
            /* The sculpt has both: creases are concave, bumps convex. */
            double lo = 1, hi = 0, cav = 0;
            for (size_t t = 0; t < 48 * 48; ++t)
                if (valid(&res, t)) {
                    lo = fmin(lo, res.signals[MB_SIG_CURVATURE][t]);
                    hi = fmax(hi, res.signals[MB_SIG_CURVATURE][t]);
                    cav = fmax(cav, res.signals[MB_SIG_CAVITY][t]);
                }
            assert_true(lo < 0.3 && hi > 0.7 && cav > 0.4);
        } else {
            assert_memory_equal(res.coverage, ref.coverage, 48 * 48);
            double worst = 0;
            for (size_t t = 0; t < 48 * 48; ++t)
                if (valid(&res, t) && valid(&ref, t))
                    for (int s = MB_SIG_CURVATURE; s <= MB_SIG_CAVITY; ++s)
                        worst = fmax(worst, fabs(res.signals[s][t] - ref.signals[s][t]));
            if (worst > 1e-4)
                fail_msg("scale %g: maps differ by up to %g", scales[si], worst);
            mb_bake_result_free(&res);
        }
        mb_mesh_free(&low), mb_mesh_free(&high);
    }
    mb_bake_result_free(&ref);
}

/* ---------------------------------------------------------------- vertex colours, materials */

/* The painted mask lands where it was painted: texels further than one high-poly quad diagonal
 * (plus half a texel diagonal) inside the disc are exactly 1, outside exactly 0; the linear G and
 * B reproduce the texel centre's u and v; A is exactly 1. */
static void test_vertex_colors(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    const int n = 64, W = 64;
    mb_test_check(mb_fixture_painted_plane(n, &low, &high, &err), &err);
    mb_bake_options o = options(W, BIT(MB_SIG_VERTEX_COLOR_R) | BIT(MB_SIG_VERTEX_COLOR_G) |
                                       BIT(MB_SIG_VERTEX_COLOR_B) | BIT(MB_SIG_VERTEX_COLOR_A));
    mb_bake_result res;
    bake(&low, &high, &o, &res);
    const double margin = 2.0 / n * sqrt(2.0);
    int inside = 0, outside = 0;
    for (int j = 0; j < W; ++j)
        for (int i = 0; i < W; ++i) {
            size_t t = (size_t)j * W + i;
            double u = (i + 0.5) / W, v = (j + 0.5) / W, x = 2 * u - 1, z = 2 * v - 1;
            double d = hypot(x - MB_FIXTURE_PAINT_X, z - MB_FIXTURE_PAINT_Z) - MB_FIXTURE_PAINT_R;
            assert_true(valid(&res, t));
            float r = res.signals[MB_SIG_VERTEX_COLOR_R][t];
            if (d < -margin) {
                assert_true(r == 1.0f);
                ++inside;
            } else if (d > margin) {
                assert_true(r == 0.0f);
                ++outside;
            } else {
                assert_true(r >= 0.0f && r <= 1.0f);
            }
            assert_true(fabs(res.signals[MB_SIG_VERTEX_COLOR_G][t] - u) < 1e-6);
            assert_true(fabs(res.signals[MB_SIG_VERTEX_COLOR_B][t] - v) < 1e-6);
            assert_true(res.signals[MB_SIG_VERTEX_COLOR_A][t] == 1.0f);
        }
    assert_true(inside > 400 && outside > 2000);
    assert_int_equal(res.stats.rays_ao, 0);
    mb_bake_result_free(&res);
    /* Asked for a footprint, the colours are its mean over the texel's area (a box filter): the
     * linear G and B come within the net's bound of the texel centre's u and v (32 positions of
     * a (0,5,2)-net put one in each 1/32 column and row, so their mean offset is within 1/64 of
     * the centre), the mask stays exact away from its edge. */
    o.footprint_samples = 32;
    bake(&low, &high, &o, &res);
    assert_string_equal(res.stats.passes[0].name, "footprint");
    const double bound = 1.0 / (64.0 * W) + 1e-6;
    for (int j = 0; j < W; ++j)
        for (int i = 0; i < W; ++i) {
            size_t t = (size_t)j * W + i;
            double u = (i + 0.5) / W, v = (j + 0.5) / W, x = 2 * u - 1, z = 2 * v - 1;
            double d = hypot(x - MB_FIXTURE_PAINT_X, z - MB_FIXTURE_PAINT_Z) - MB_FIXTURE_PAINT_R;
            float r = res.signals[MB_SIG_VERTEX_COLOR_R][t];
            assert_true(d < -margin ? r == 1.0f : d > margin ? r == 0.0f : r >= 0.0f && r <= 1.0f);
            if (fabs(res.signals[MB_SIG_VERTEX_COLOR_G][t] - u) > bound ||
                fabs(res.signals[MB_SIG_VERTEX_COLOR_B][t] - v) > bound)
                fail_msg("texel %d %d: G %.7f B %.7f, centre %.7f %.7f (bound %.2g)", i, j,
                         (double)res.signals[MB_SIG_VERTEX_COLOR_G][t], (double)res.signals[MB_SIG_VERTEX_COLOR_B][t],
                         u, v, bound);
        }
    mb_bake_result_free(&res);
    mb_mesh_free(&low), mb_mesh_free(&high);
}

/* The high poly's material at the hit (metal for x < 0, paint for x > 0) and the low poly's own
 * (z < 0 and z > 0), exactly; the low-poly material needs no high poly. */
static void test_materials(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_two_materials(&low, &high, &err), &err);
    const int W = 32;
    const mb_signal_set high_signals = BIT(MB_SIG_MATERIAL_METALLIC) | BIT(MB_SIG_MATERIAL_ROUGHNESS) |
                                  BIT(MB_SIG_MATERIAL_BASE_COLOR_R) | BIT(MB_SIG_MATERIAL_BASE_COLOR_G) |
                                  BIT(MB_SIG_MATERIAL_BASE_COLOR_B);
    const mb_signal_set low_signals = BIT(MB_SIG_LOW_MATERIAL_METALLIC) | BIT(MB_SIG_LOW_MATERIAL_ROUGHNESS);
    mb_bake_options o = options(W, high_signals | low_signals);
    mb_bake_result res, low_only;
    bake(&low, &high, &o, &res);
    o.signals = low_signals;
    bake(&low, NULL, &o, &low_only);
    assert_int_equal(low_only.stats.scene_built, 0);
    assert_int_equal(low_only.stats.rays_projection, 0);
    for (int j = 0; j < W; ++j)
        for (int i = 0; i < W; ++i) {
            size_t t = (size_t)j * W + i;
            int metal = i < W / 2, a = j < W / 2;
            assert_true(res.signals[MB_SIG_MATERIAL_METALLIC][t] == (metal ? 1.0f : 0.0f));
            assert_true(res.signals[MB_SIG_MATERIAL_ROUGHNESS][t] == (metal ? 0.25f : 0.75f));
            assert_true(res.signals[MB_SIG_MATERIAL_BASE_COLOR_R][t] == (metal ? 0.9f : 0.2f));
            assert_true(res.signals[MB_SIG_MATERIAL_BASE_COLOR_G][t] == (metal ? 0.6f : 0.4f));
            assert_true(res.signals[MB_SIG_MATERIAL_BASE_COLOR_B][t] == (metal ? 0.3f : 0.8f));
            assert_true(res.signals[MB_SIG_LOW_MATERIAL_METALLIC][t] == (a ? 0.3f : 0.8f));
            assert_true(res.signals[MB_SIG_LOW_MATERIAL_ROUGHNESS][t] == (a ? 0.6f : 0.1f));
            assert_true(low_only.signals[MB_SIG_LOW_MATERIAL_METALLIC][t] == (a ? 0.3f : 0.8f));
        }
    mb_bake_result_free(&res);
    mb_bake_result_free(&low_only);
    mb_mesh_free(&low), mb_mesh_free(&high);
}

/* ---------------------------------------------------------------- tangent-space normal */

static const mb_signal_set normal_signals = BIT(MB_SIG_NORMAL_X) | BIT(MB_SIG_NORMAL_Y) | BIT(MB_SIG_NORMAL_Z);

/* Flat over flat is exactly (0.5, 0.5, 1) in either convention and at any supersampling; the
 * normal pass adds no rays to the projection's. */
static void test_normal_flat_is_exact(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_plane(8, &low, &high, &err), &err);
    for (int k = 1; k <= 3; ++k)
        for (int dx = 0; dx < 2; ++dx) {
            mb_bake_options o = options(24, normal_signals);
            o.supersample = k;
            o.normal_convention = dx ? MB_NORMAL_DIRECTX : MB_NORMAL_OPENGL;
            mb_bake_result res;
            bake(&low, &high, &o, &res);
            for (size_t t = 0; t < 24 * 24; ++t)
                if (res.signals[MB_SIG_NORMAL_X][t] != 0.5f || res.signals[MB_SIG_NORMAL_Y][t] != 0.5f ||
                    res.signals[MB_SIG_NORMAL_Z][t] != 1.0f)
                    fail_msg("K=%d texel %zu: (%.9g, %.9g, %.9g)", k, t, (double)res.signals[MB_SIG_NORMAL_X][t],
                             (double)res.signals[MB_SIG_NORMAL_Y][t], (double)res.signals[MB_SIG_NORMAL_Z][t]);
            assert_int_equal(res.stats.pass_count, 2);
            assert_string_equal(res.stats.passes[1].name, "normal");
            assert_int_equal(res.stats.passes[1].rays, 0);
            assert_int_equal(res.stats.rays_projection, (uint64_t)24 * 24 * k * k); /* one ray a sample */
            mb_bake_result_free(&res);
        }
    mb_mesh_free(&low), mb_mesh_free(&high);
}

/* A tilted high plane over the flat low: the plane's frame is T = +X (u grows with x), B = -Z
 * (v grows with z, down the image; OpenGL +Y is up), N = +Y. Tilting the high about Z by a gives
 * the normal (-sin a, cos a, 0), i.e. (-sin a, 0, cos a) in tangent space; about X by b gives
 * (0, cos b, sin b), i.e. (0, -sin b, cos b). DirectX negates Y. */
static void test_normal_tilted_plane(void **state)
{
    (void)state;
    mb_error err = {{0}};
    const double a = 20.0 * M_PI / 180.0, b = -35.0 * M_PI / 180.0;
    const double about_z[9] = {cos(a), -sin(a), 0, sin(a), cos(a), 0, 0, 0, 1};
    const double about_x[9] = {1, 0, 0, 0, cos(b), -sin(b), 0, sin(b), cos(b)};
    const double want[2][3] = {{-sin(a), 0, cos(a)}, {0, -sin(b), cos(b)}};
    for (int c = 0; c < 2; ++c)
        for (int dx = 0; dx < 2; ++dx) {
            mb_mesh low = {0}, high = {0};
            mb_test_check(mb_fixture_plane(4, &low, &high, &err), &err);
            mb_mesh_transform(&high, 1.5, c == 0 ? about_z : about_x, NULL);
            mb_bake_options o = options(16, normal_signals);
            o.ray_front = o.ray_back = 2.0;
            o.normal_convention = dx ? MB_NORMAL_DIRECTX : MB_NORMAL_OPENGL;
            mb_bake_result res;
            bake(&low, &high, &o, &res);
            for (size_t t = 0; t < 256; ++t) {
                assert_true(valid(&res, t));
                double m[3] = {want[c][0], want[c][1] * (dx ? -1 : 1), want[c][2]};
                for (int k = 0; k < 3; ++k)
                    if (fabs(res.signals[MB_SIG_NORMAL_X + k][t] - (m[k] * 0.5 + 0.5)) > 1e-6)
                        fail_msg("tilt %d dx %d texel %zu component %d: %.7f, want %.7f", c, dx, t, k,
                                 (double)res.signals[MB_SIG_NORMAL_X + k][t], m[k] * 0.5 + 0.5);
            }
            mb_bake_result_free(&res);
            mb_mesh_free(&low), mb_mesh_free(&high);
        }
}

/* The round trip: bake the noisy sphere's normals onto the UV sphere, quantise the map to 8 bits
 * as a PNG would, and decode it the way a MikkTSpace shader does with the exported frame
 * (mb_mesh_corner_frames, what the glTF carries): normalize(m.x T + m.y B + m.z N) with T, N
 * interpolated and B = w cross(N, T). It must agree with the high poly's shading normal at the
 * texel's hit (projected here again) within 1 degree everywhere; it agrees within about 0.5
 * degree (8-bit steps), while ignoring the frame (reading the map as world space) would not. */
static void test_normal_round_trip(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_spheres(30000, 0.08, &low, &high, &err), &err);
    const int W = 96;
    mb_bake_options o = options(W, normal_signals);
    mb_bake_result res;
    bake(&low, &high, &o, &res);

    float *cn = malloc(9 * low.triangle_count * sizeof *cn), *ct = malloc(12 * low.triangle_count * sizeof *ct);
    float *welded = malloc(3 * low.vertex_count * sizeof *welded);
    mb_test_check(mb_mesh_corner_frames(&low, cn, ct, &err), &err);
    mb_test_check(mb_mesh_welded_normals(&low, welded, &err), &err);
    mb_scene scene;
    mb_scene_options so = {.threads = 2};
    mb_test_check(mb_scene_create(&scene, &high, &so, &err), &err);
    mb_test_check(mb_scene_build(&scene, &err), &err);
    mb_projector projector = {&scene, &low, welded, NULL, (float)res.stats.ray_front, (float)res.stats.ray_back,
                              res.stats.backface, res.stats.projection, NULL, 0};
    mb_raster_bins bins;
    mb_test_check(mb_raster_bins_build_wrap(&low, W, W, W, res.stats.uv_wrap, &bins, &err), &err);
    mb_texel_sample *samples = malloc((size_t)W * W * sizeof *samples);
    mb_raster_tile_stats rs;
    mb_raster_tile(&low, &bins, 0, 1, samples, &rs);

    double worst = 0, worst_world = 0;
    size_t checked = 0;
    for (size_t t = 0; t < (size_t)W * W; ++t) {
        if (!valid(&res, t) || samples[t].triangle == MB_NO_TRIANGLE)
            continue;
        mb_surface_hit hit;
        uint64_t rays = 0;
        assert_true(mb_project_sample(&projector, &samples[t], &hit, &rays));
        double m[3], n[3] = {0, 0, 0}, tg[3] = {0, 0, 0}, w = 0;
        for (int k = 0; k < 3; ++k) {
            float q = roundf(res.signals[MB_SIG_NORMAL_X + k][t] * 255.0f) / 255.0f;
            m[k] = 2.0 * q - 1.0;
        }
        const uint32_t tri = samples[t].triangle;
        for (int k = 0; k < 3; ++k) {
            double bk = samples[t].bary[k];
            for (int c = 0; c < 3; ++c) {
                n[c] += bk * cn[9 * tri + 3 * k + c];
                tg[c] += bk * ct[12 * tri + 4 * k + c];
            }
            w += bk * ct[12 * tri + 4 * k + 3];
        }
        double sign = w < 0 ? -1 : 1;
        double bt[3] = {sign * (n[1] * tg[2] - n[2] * tg[1]), sign * (n[2] * tg[0] - n[0] * tg[2]),
                        sign * (n[0] * tg[1] - n[1] * tg[0])};
        double r[3], len = 0, dot = 0, dot_world = 0, len_m = 0;
        for (int c = 0; c < 3; ++c) {
            r[c] = m[0] * tg[c] + m[1] * bt[c] + m[2] * n[c];
            len += r[c] * r[c];
            len_m += m[c] * m[c];
        }
        for (int c = 0; c < 3; ++c) {
            dot += r[c] / sqrt(len) * hit.shading_normal[c];
            dot_world += m[c] / sqrt(len_m) * hit.shading_normal[c];
        }
        worst = fmax(worst, acos(fmin(1.0, dot)) * 180.0 / M_PI);
        worst_world = fmax(worst_world, acos(fmin(1.0, dot_world)) * 180.0 / M_PI);
        ++checked;
    }
    print_message("round trip over %zu texels: worst %.3f degrees (world-space misreading: %.1f)\n", checked, worst,
                  worst_world);
    assert_true(checked > (size_t)W * W / 3);
    assert_true(worst < 1.0);
    assert_true(worst_world > 10.0);
    free(samples), free(cn), free(ct), free(welded);
    mb_raster_bins_free(&bins);
    mb_scene_free(&scene);
    mb_bake_result_free(&res);
    mb_mesh_free(&low), mb_mesh_free(&high);
}

/* ---------------------------------------------------------------- determinism */

/* Every signal at once on the noisy sphere with colours and per-triangle materials: the same
 * bits for 1 and 2 threads and tile sizes 64 and 7, with supersampling 2 (normal-variance with
 * its own footprint) and 4 (the projection's). */
static void test_every_signal_deterministic(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_spheres(8000, 0.08, &low, &high, &err), &err);
    high.colors = malloc(4 * high.vertex_count * sizeof(float));
    for (size_t v = 0; v < high.vertex_count; ++v)
        for (int c = 0; c < 4; ++c)
            high.colors[4 * v + c] = (float)(0.5 + 0.5 * sin(3.0 * high.positions[3 * v + (size_t)c % 3] + c));
    mb_mesh *both[2] = {&low, &high};
    for (int m = 0; m < 2; ++m) {
        mb_mesh *mesh = both[m];
        mesh->material_count = 3;
        mesh->materials = calloc(3, sizeof(mb_material));
        mesh->triangle_materials = malloc(mesh->triangle_count * sizeof(uint32_t));
        for (int i = 0; i < 3; ++i) {
            mesh->materials[i].metallic = 0.2f * (float)i;
            mesh->materials[i].roughness = 0.9f - 0.3f * (float)i;
        }
        for (size_t t = 0; t < mesh->triangle_count; ++t)
            mesh->triangle_materials[t] = (uint32_t)(t % 7 % 3);
    }
    for (int k = 2; k <= 4; k += 2) {
        mb_bake_result ref, other;
        mb_bake_options o = options(40, MB_SIGNAL_ALL);
        o.supersample = k;
        o.samples = 8;
        o.seed = 99;
        o.padding = 4;
        o.threads = 1;
        bake(&low, &high, &o, &ref);
        o.threads = 2;
        o.tile_size = 7;
        bake(&low, &high, &o, &other);
        for (int s = 0; s < MB_SIG_COUNT; ++s)
            if (memcmp(ref.signals[s], other.signals[s], 40 * 40 * sizeof(float)))
                fail_msg("K=%d: signal %s differs between 1 thread / 64-tiles and 2 threads / 7-tiles", k,
                         mb_signal_name((mb_signal)s));
        for (int i = 0; i < ref.stats.pass_count; ++i) {
            assert_int_equal(ref.stats.passes[i].rays, other.stats.passes[i].rays);
            assert_int_equal(ref.stats.passes[i].texels, other.stats.passes[i].texels);
        }
        mb_bake_result_free(&ref);
        mb_bake_result_free(&other);
    }
    mb_mesh_free(&low), mb_mesh_free(&high);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_flat_gives_base_exactly),
        cmocka_unit_test(test_fine_facets_give_analytic_drop),
        cmocka_unit_test(test_drop_grows_as_resolution_falls),
        cmocka_unit_test(test_raw_curvature),
        cmocka_unit_test(test_curvature_map_plane_and_sphere),
        cmocka_unit_test(test_curvature_is_scale_free),
        cmocka_unit_test(test_vertex_colors),
        cmocka_unit_test(test_materials),
        cmocka_unit_test(test_normal_flat_is_exact),
        cmocka_unit_test(test_normal_tilted_plane),
        cmocka_unit_test(test_normal_round_trip),
        cmocka_unit_test(test_every_signal_deterministic),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
