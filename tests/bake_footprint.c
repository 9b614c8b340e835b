/* bake_footprint.c - derived smoothness against the exact texel mean of the unit normals, on
 * detail finer than a texel (mb_fixture_bumps): whole and fractional periods a texel, one-way
 * ridges and random-phase waves, at several seeds, at the default footprint.
 *
 * The exact answer of a texel: l, the length of the mean of the high poly's unit shading normals
 * over the texel's square (the footprint of a flat low poly projected straight down), by a fine
 * midpoint rule over the mesh's own interpolated normals (mb_fixture_bumps_mean_length), then
 * the pass's vMF fit and HDRP's conventions. Base smoothness 0.5, a 16 x 16 map. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "fixtures/fixtures.h"
#include "maskbake.h"
#include "test_util.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define BIT MB_SIGNAL_BIT
#define BASE 0.5
#define TOLERANCE 0.01
#define QUADRATURE 256 /* midpoint points a texel side for the exact answer */


typedef struct bumps_case {
    const char *name;
    mb_bumps_kind kind;
    double periods;
} bumps_case;

static const bumps_case cases[] = {
    {"eggcrate 2", MB_BUMPS_EGGCRATE, 2},    {"eggcrate 3", MB_BUMPS_EGGCRATE, 3},
    {"eggcrate 4", MB_BUMPS_EGGCRATE, 4},    {"eggcrate 4.37", MB_BUMPS_EGGCRATE, 4.37},
    {"eggcrate 5.3", MB_BUMPS_EGGCRATE, 5.3}, {"eggcrate 6", MB_BUMPS_EGGCRATE, 6},
    {"ridges 2", MB_BUMPS_RIDGES, 2},        {"ridges 4", MB_BUMPS_RIDGES, 4},
    {"ridges 4.37", MB_BUMPS_RIDGES, 4.37},  {"ridges 6", MB_BUMPS_RIDGES, 6},
    {"random 3", MB_BUMPS_RANDOM, 3},        {"random 6", MB_BUMPS_RANDOM, 6},
};

/* The window of the 16 x 16 map the low covers: 4 x 4 texels, so fractional periods meet the
 * texels at 16 phases while the high stays small. */
static mb_bumps bumps_of(const bumps_case *c)
{
    mb_bumps b;
    memset(&b, 0, sizeof b);
    b.kind = c->kind;
    b.periods = c->periods;
    b.map = 16;
    b.first = 6;
    b.count = 4;
    b.seed = 3;
    return b;
}

/* The smooth eggcrate at a whole number of periods has l = 0.8753 and smoothness 0.4086 (the
 * issue's 0.874 and 0.408, to the figures given); a mesh of 32 segments a period comes within
 * 2e-3 of that l (its interpolated normals are what the bake reads, and what `exact` means
 * below; at the 8 segments a period the other tests use, linear interpolation smooths the
 * slopes and l is about 0.02 higher). */
static void test_fixture_reproduces_exact_figures(void **state)
{
    (void)state;
    for (int p = 2; p <= 6; p += 2) {
        const bumps_case c = {"eggcrate", MB_BUMPS_EGGCRATE, p};
        mb_bumps b = bumps_of(&c);
        b.segments_per_period = 32;
        b.count = 1, b.first = 7;
        mb_mesh high = {0};
        mb_error err = {{0}};
        mb_test_check(mb_fixture_bumps(&b, NULL, &high, &err), &err);
        double smooth = mb_fixture_bumps_mean_length(&b, NULL, 7, 7, 4 * QUADRATURE, 1);
        double mesh = mb_fixture_bumps_mean_length(&b, &high, 7, 7, 4 * QUADRATURE, 0);
        print_message("%d periods: l %.4f (smooth surface), %.4f (mesh), smoothness %.4f, %.4f\n", p, smooth, mesh,
                      mb_fixture_smoothness_of_length(smooth, BASE), mb_fixture_smoothness_of_length(mesh, BASE));
        assert_true(fabs(smooth - 0.8753) < 2e-4);
        assert_true(fabs(mesh - smooth) < 2e-3);
        assert_true(fabs(mb_fixture_smoothness_of_length(smooth, BASE) - 0.4086) < 2e-4);
        mb_mesh_free(&high);
    }
}

/* One case at one footprint count (0: the default) and seed: the largest |error| of a texel,
 * the sum of the squared errors and the footprint's rays. */
static void bake_case(const mb_mesh *low, const mb_mesh *high, const mb_bumps *b, const double *exact, int count,
                      uint64_t seed, double *max_err, double *sum2, uint64_t *rays)
{
    mb_error err = {{0}};
    mb_bake_options o = mb_test_bake_options(16, 4);
    o.signals_given = 1;
    o.signals = BIT(MB_SIG_NORMAL_VARIANCE) | BIT(MB_SIG_FILTERED_SMOOTHNESS);
    o.has_base_smoothness = 1;
    o.base_smoothness = (float)BASE;
    o.seed = seed;
    o.footprint_samples = count;
    mb_bake_result res;
    mb_test_check(mb_bake(low, high, &o, &res, &err), &err);
    *max_err = 0;
    for (int j = b->first; j < b->first + b->count; ++j)
        for (int i = b->first; i < b->first + b->count; ++i) {
            const size_t t = (size_t)j * 16 + (size_t)i;
            assert_true(res.coverage[t] && !res.miss[t]);
            const double e = res.signals[MB_SIG_FILTERED_SMOOTHNESS][t] - exact[t];
            *max_err = fmax(*max_err, fabs(e));
            *sum2 += e * e;
        }
    assert_string_equal(res.stats.passes[0].name, "footprint");
    *rays = res.stats.passes[0].rays;
    mb_bake_result_free(&res);
}

/* At the default footprint every texel is within TOLERANCE of its exact smoothness, on every
 * case at several seeds: every texel of these fixtures spreads, so each takes
 * MB_FOOTPRINT_SAMPLES_REFINED positions. bench_footprint measured, over 4 seeds of 64 texels
 * each, the largest texel error 0.0025 (eggcrate 4) and rms errors up to 0.0009: TOLERANCE is
 * more than ten of those rms, and the test also checks that the rms over all texels and seeds
 * stays below RMS_TOLERANCE (a third of TOLERANCE). Before the refinement, the default of 32
 * positions everywhere erred by up to 0.027. Every case runs before the test fails. */
#define RMS_TOLERANCE 0.0033
static void test_smoothness_within_tolerance_of_exact(void **state)
{
    (void)state;
    static const uint64_t seeds[] = {7, 1, 12345};
    double worst_texel = 0, sum2 = 0;
    long n = 0;
    int failures = 0;
    for (size_t ci = 0; ci < sizeof cases / sizeof cases[0]; ++ci) {
        mb_bumps b = bumps_of(&cases[ci]);
        mb_mesh low = {0}, high = {0};
        mb_error err = {{0}};
        mb_test_check(mb_fixture_bumps(&b, &low, &high, &err), &err);
        double exact[16 * 16];
        for (int j = b.first; j < b.first + b.count; ++j)
            for (int i = b.first; i < b.first + b.count; ++i)
                exact[j * 16 + i] = mb_fixture_smoothness_of_length(mb_fixture_bumps_mean_length(&b, &high, i, j, QUADRATURE, 0), BASE);
        for (size_t si = 0; si < sizeof seeds / sizeof seeds[0]; ++si) {
            double max_err, case2 = 0;
            uint64_t rays;
            bake_case(&low, &high, &b, exact, 0, seeds[si], &max_err, &case2, &rays);
            const int texels = b.count * b.count;
            print_message("%-14s seed %5llu: max |error| %.4f, rms %.4f, %.0f positions a texel\n", cases[ci].name,
                          (unsigned long long)seeds[si], max_err, sqrt(case2 / texels), (double)rays / texels);
            worst_texel = fmax(worst_texel, max_err);
            sum2 += case2, n += texels;
            if (max_err > TOLERANCE) {
                print_error("%s seed %llu: a texel off its exact smoothness by %.4f\n", cases[ci].name,
                            (unsigned long long)seeds[si], max_err);
                failures++;
            }
        }
        mb_mesh_free(&low), mb_mesh_free(&high);
    }
    print_message("worst texel %.4f, rms %.4f over %ld texels\n", worst_texel, sqrt(sum2 / n), n);
    assert_int_equal(failures, 0);
    assert_true(sqrt(sum2 / n) < RMS_TOLERANCE);
}

/* Smooth normals (ridges of 0.1 period a texel: the normal turns a little across each texel)
 * under a glossy base, where a small error in l is a large one in smoothness: at 16 positions
 * everywhere the map's mean smoothness is unbiased, within SMOOTH_BIAS of the exact mean at
 * every seed, and every texel within SMOOTH_TEXEL. Measured (seeds 7, 1, 12345): mean errors
 * -0.0003, -0.0005, +0.0000 (the mean of 16 texels scatters by about 0.0003), worst texel
 * 0.0025. Estimating l^2 as (|S|^2 - sum |n_i|^2) / (n (n - 1)), right for independent
 * positions, over-corrects on the net's, which resolve smooth normals: the mean erred low by
 * 0.0031 to 0.0036, a texel by up to 0.0063. At the default every texel refines, most to 1024
 * for their spread, the smoothest to 64 for their smoothness's move from the base (784
 * positions a texel on average): every texel within SMOOTH_DEFAULT (measured 0.0002). */
#define SMOOTH_BIAS 0.0015
#define SMOOTH_TEXEL 0.006
#define SMOOTH_DEFAULT 0.0015
static void test_smooth_normals_unbiased_at_glossy_base(void **state)
{
    (void)state;
    const bumps_case c = {"ridges", MB_BUMPS_RIDGES, 0.1};
    mb_bumps b = bumps_of(&c);
    b.segments_per_period = 256;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_bumps(&b, &low, &high, &err), &err);
    const double base = 0.9;
    double exact[16 * 16];
    for (int j = b.first; j < b.first + b.count; ++j)
        for (int i = b.first; i < b.first + b.count; ++i)
            exact[j * 16 + i] = mb_fixture_smoothness_of_length(mb_fixture_bumps_mean_length(&b, &high, i, j, QUADRATURE, 0), base);
    static const uint64_t seeds[] = {7, 1, 12345};
    for (size_t si = 0; si < sizeof seeds / sizeof seeds[0]; ++si) {
        mb_bake_options o = mb_test_bake_options(16, 4);
        o.signals_given = 1;
        o.signals = BIT(MB_SIG_FILTERED_SMOOTHNESS);
        o.has_base_smoothness = 1;
        o.base_smoothness = (float)base;
        o.seed = seeds[si];
        o.footprint_samples = 16;
        o.ray_front = o.ray_back = 1.0; /* the long waves stand far off the low */
        mb_bake_result res;
        mb_test_check(mb_bake(&low, &high, &o, &res, &err), &err);
        double worst = 0, mean = 0, shift = 0;
        for (int j = b.first; j < b.first + b.count; ++j)
            for (int i = b.first; i < b.first + b.count; ++i) {
                const size_t t = (size_t)j * 16 + (size_t)i;
                assert_true(res.coverage[t] && !res.miss[t]);
                const double e = res.signals[MB_SIG_FILTERED_SMOOTHNESS][t] - exact[t];
                worst = fmax(worst, fabs(e));
                mean += e / (b.count * b.count);
                shift += (base - exact[t]) / (b.count * b.count);
            }
        print_message("seed %llu: base minus exact %.4f, mean error %+.5f, worst texel %.5f\n",
                      (unsigned long long)seeds[si], shift, mean, worst);
        assert_true(shift > 0.02); /* the detail moves the smoothness: there is something to get right */
        assert_true(fabs(mean) < SMOOTH_BIAS);
        assert_true(worst < SMOOTH_TEXEL);
        mb_bake_result_free(&res);
        /* The default: these texels do not spread past the threshold, but their smoothness moves
         * far from the base, so they take the shifted count (64), between 16 and 1024. */
        o.footprint_samples = 0;
        mb_test_check(mb_bake(&low, &high, &o, &res, &err), &err);
        double worst_default = 0;
        for (int j = b.first; j < b.first + b.count; ++j)
            for (int i = b.first; i < b.first + b.count; ++i) {
                const size_t t = (size_t)j * 16 + (size_t)i;
                worst_default = fmax(worst_default, fabs(res.signals[MB_SIG_FILTERED_SMOOTHNESS][t] - exact[t]));
            }
        const double positions = (double)res.stats.passes[0].rays / (b.count * b.count);
        print_message("  default: %.0f positions a texel, worst texel %.5f\n", positions, worst_default);
        assert_true(positions > 16 && positions < MB_FOOTPRINT_SAMPLES_REFINED);
        assert_true(worst_default < SMOOTH_DEFAULT);
        mb_bake_result_free(&res);
    }
    mb_mesh_free(&low), mb_mesh_free(&high);
}

/* The refinement decides per texel from the texel's own positions: ridges of slope 0.13 spread
 * by about the threshold (1 - l near s^2 / 4 = 0.004), so some texels refine and others do
 * not, and the bake gives the same bits at 1 thread with 5-texel tiles as at 2 threads with 64-texel ones.
 * A count that is given is that count everywhere: no texel refines. */
static void test_refinement_is_per_texel(void **state)
{
    (void)state;
    const bumps_case c = {"ridges", MB_BUMPS_RIDGES, 4.37};
    mb_bumps b = bumps_of(&c);
    b.slope = 0.13;
    b.first = 0, b.count = 16;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_bumps(&b, &low, &high, &err), &err);
    mb_bake_options o = mb_test_bake_options(16, 4);
    o.signals_given = 1;
    o.signals = BIT(MB_SIG_NORMAL_VARIANCE) | BIT(MB_SIG_FILTERED_SMOOTHNESS);
    mb_bake_result a, one, given;
    mb_test_check(mb_bake(&low, &high, &o, &a, &err), &err);
    o.threads = 1, o.tile_size = 5;
    mb_test_check(mb_bake(&low, &high, &o, &one, &err), &err);
    o.footprint_samples = MB_FOOTPRINT_SAMPLES_DEFAULT;
    mb_test_check(mb_bake(&low, &high, &o, &given, &err), &err);
    const uint64_t texels = 16 * 16, rays = a.stats.passes[0].rays;
    const uint64_t refined = (rays - MB_FOOTPRINT_SAMPLES_DEFAULT * texels) /
                             (MB_FOOTPRINT_SAMPLES_REFINED - MB_FOOTPRINT_SAMPLES_DEFAULT);
    print_message("%llu of %llu texels refined\n", (unsigned long long)refined, (unsigned long long)texels);
    assert_true(refined > 0 && refined < texels);
    assert_int_equal(one.stats.passes[0].rays, rays);
    assert_int_equal(given.stats.passes[0].rays, MB_FOOTPRINT_SAMPLES_DEFAULT * texels);
    assert_memory_equal(a.signals[MB_SIG_NORMAL_VARIANCE], one.signals[MB_SIG_NORMAL_VARIANCE], texels * sizeof(float));
    assert_memory_equal(a.signals[MB_SIG_FILTERED_SMOOTHNESS], one.signals[MB_SIG_FILTERED_SMOOTHNESS],
                        texels * sizeof(float));
    mb_bake_result_free(&a), mb_bake_result_free(&one), mb_bake_result_free(&given);
    mb_mesh_free(&low), mb_mesh_free(&high);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fixture_reproduces_exact_figures),
        cmocka_unit_test(test_smoothness_within_tolerance_of_exact),
        cmocka_unit_test(test_refinement_is_per_texel),
        cmocka_unit_test(test_smooth_normals_unbiased_at_glossy_base),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
