/* bake_footprint.c - derived smoothness against the exact texel mean of the unit normals, on
 * detail finer than a texel (mb_fixture_bumps): whole and fractional periods a texel, one-way
 * ridges and random-phase waves, at several seeds.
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
    {"ridges 4", MB_BUMPS_RIDGES, 4},        {"ridges 4.37", MB_BUMPS_RIDGES, 4.37},
    {"random 6", MB_BUMPS_RANDOM, 6},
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

/* One case at one footprint count and seed: the largest |error| of a texel and the error of the
 * map's mean (the covered texels'). */
static void bake_case(const mb_mesh *low, const mb_mesh *high, const mb_bumps *b, const double *exact, int count,
                      uint64_t seed, double *max_err, double *mean_err)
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
    double sum = 0;
    int n = 0;
    *max_err = 0;
    for (int j = b->first; j < b->first + b->count; ++j)
        for (int i = b->first; i < b->first + b->count; ++i) {
            const size_t t = (size_t)j * 16 + (size_t)i;
            assert_true(res.coverage[t] && !res.miss[t]);
            const double e = res.signals[MB_SIG_FILTERED_SMOOTHNESS][t] - exact[t];
            *max_err = fmax(*max_err, fabs(e));
            sum += e, ++n;
        }
    *mean_err = sum / n;
    mb_bake_result_free(&res);
}

/* At the default footprint the map's mean smoothness is within TOLERANCE of the exact mean
 * and every texel within TEXEL_TOLERANCE; at 512 positions every texel is within
 * FINE_TOLERANCE. On every case at several seeds. bench_footprint measured, over 4 seeds of 64
 * texels each: at 32 positions the largest texel error 0.025 and rms errors up to 0.0096, bias
 * up to +0.0044 (so the mean of 16 texels errs by about 0.005 at most); at 512, the largest
 * 0.013 and rms 0.0027 at most. Every case runs before the test fails. */
#define TEXEL_TOLERANCE 0.06
#define FINE_TOLERANCE 0.025
static void test_smoothness_within_tolerance_of_exact(void **state)
{
    (void)state;
    static const uint64_t seeds[] = {7, 1, 12345};
    double worst_mean = 0, worst_texel = 0, worst_fine = 0;
    int failures = 0;
    for (size_t ci = 0; ci < sizeof cases / sizeof cases[0]; ++ci) {
        mb_bumps b = bumps_of(&cases[ci]);
        mb_mesh low = {0}, high = {0};
        mb_error err = {{0}};
        mb_test_check(mb_fixture_bumps(&b, &low, &high, &err), &err);
        double exact[16 * 16], exact_mean = 0;
        for (int j = b.first; j < b.first + b.count; ++j)
            for (int i = b.first; i < b.first + b.count; ++i) {
                exact[j * 16 + i] = mb_fixture_smoothness_of_length(mb_fixture_bumps_mean_length(&b, &high, i, j, QUADRATURE, 0), BASE);
                exact_mean += exact[j * 16 + i] / (b.count * b.count);
            }
        for (size_t si = 0; si < sizeof seeds / sizeof seeds[0]; ++si) {
            double max_err, mean_err, fine_max, fine_mean;
            bake_case(&low, &high, &b, exact, 0, seeds[si], &max_err, &mean_err);
            bake_case(&low, &high, &b, exact, 512, seeds[si], &fine_max, &fine_mean);
            print_message("%-14s seed %5llu: exact mean %.4f; default: mean error %+.4f, max |error| %.4f; 512: max "
                          "|error| %.4f\n",
                          cases[ci].name, (unsigned long long)seeds[si], exact_mean, mean_err, max_err, fine_max);
            worst_mean = fmax(worst_mean, fabs(mean_err));
            worst_texel = fmax(worst_texel, max_err);
            worst_fine = fmax(worst_fine, fine_max);
            if (fabs(mean_err) > TOLERANCE || max_err > TEXEL_TOLERANCE || fine_max > FINE_TOLERANCE) {
                print_error("%s seed %llu: off its exact smoothness by %.4f (mean), %.4f (a texel), %.4f (a texel at 512)\n",
                            cases[ci].name, (unsigned long long)seeds[si], fabs(mean_err), max_err, fine_max);
                failures++;
            }
        }
        mb_mesh_free(&low), mb_mesh_free(&high);
    }
    print_message("worst: mean %.4f, texel %.4f, texel at 512 %.4f\n", worst_mean, worst_texel, worst_fine);
    assert_int_equal(failures, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fixture_reproduces_exact_figures),
        cmocka_unit_test(test_smoothness_within_tolerance_of_exact),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
