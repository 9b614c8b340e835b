/* bake_adaptive.c - adaptive sampling (bake/adaptive.c): the batch schedule, the half-width
 * formula, the stopping rule, honesty of the interval on integrands with exact answers, and a
 * bake through mb_bake.
 *
 * The statistical tests run the real decision code on the samplers' real points against
 * disks inside the unit square (area pi r^2 exactly), so no rays are needed. The coverage
 * bound: texel outcomes are independent, so the count of texels outside their interval is
 * binomial; the assertions keep 5 of its sigmas of margin below the nominal 5%.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "bake/adaptive.h"
#include "bake/sampler.h"
#include "fixtures/fixtures.h"
#include "maskbake.h"
#include "test_util.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static mb_adaptive settings(double target, int lo, int hi)
{
    mb_adaptive a;
    mb_error err = {{0}};
    mb_result r = mb_adaptive_init(&a, target, lo, hi, MB_SAMPLER_SOBOL, &err);
    if (r != MB_OK)
        fail_msg("init: %s", err.message);
    return a;
}

/* Defaults, and every invalid setting is a usage error naming it. */
static void test_init_validates(void **state)
{
    (void)state;
    mb_adaptive a;
    mb_error err = {{0}};
    assert_int_equal(mb_adaptive_init(&a, 0.01, 0, 0, MB_SAMPLER_DEFAULT, &err), MB_OK);
    assert_int_equal(a.samples_min, 16);
    assert_int_equal(a.samples_max, 1024);
    assert_int_equal(mb_adaptive_init(&a, 0.01, 0, 0, MB_SAMPLER_RANDOM, &err), MB_OK);
    const struct { double e; int lo, hi; mb_sampler_kind k; const char *word; } bad[] = {
        {0, 0, 0, MB_SAMPLER_SOBOL, "target"}, {-1, 0, 0, MB_SAMPLER_SOBOL, "target"},
        {NAN, 0, 0, MB_SAMPLER_SOBOL, "target"}, {INFINITY, 0, 0, MB_SAMPLER_SOBOL, "target"},
        {0.01, 24, 0, MB_SAMPLER_SOBOL, "min"}, {0.01, 4, 0, MB_SAMPLER_SOBOL, "min"},
        {0.01, 64, 32, MB_SAMPLER_SOBOL, "max"}, {0.01, 0, 1000, MB_SAMPLER_SOBOL, "max"},
        {0.01, 0, 1 << 21, MB_SAMPLER_SOBOL, "max"}, {0.01, 0, 0, MB_SAMPLER_STRATIFIED, "stratified"}};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        err.message[0] = 0;
        assert_int_equal(mb_adaptive_init(&a, bad[i].e, bad[i].lo, bad[i].hi, bad[i].k, &err), MB_ERR_USAGE);
        if (!strstr(err.message, bad[i].word))
            fail_msg("case %zu: '%s' does not name '%s'", i, err.message, bad[i].word);
    }
}

/* The half-width: when every ray agrees 1/T for sobol, ln(20)/T for random; otherwise the t
 * spread of the block means, scaled by 8^(-1/4) for sobol's nets and not for random's
 * independent blocks, never below ln(20)/T. */
static void test_half_width_formula(void **state)
{
    (void)state;
    mb_adaptive sobol = settings(0.01, 16, 1024), random;
    mb_error err = {{0}};
    assert_int_equal(mb_adaptive_init(&random, 0.01, 16, 1024, MB_SAMPLER_RANDOM, &err), MB_OK);
    uint32_t all_open[8] = {4, 4, 4, 4, 4, 4, 4, 4}, none[8] = {0};
    assert_true(fabs(mb_adaptive_half_width(&sobol, all_open, 8, 32) - 1.0 / 32) < 1e-9);
    assert_true(fabs(mb_adaptive_half_width(&sobol, none, 8, 32) - 1.0 / 32) < 1e-9);
    assert_true(fabs(mb_adaptive_half_width(&random, none, 8, 32) - 2.995732 / 32) < 1e-6);
    /* Block means 0 and 1 alternating over 8 blocks of 64: s = sqrt(8 * 0.25 / 7). */
    uint32_t alt[8] = {0, 64, 0, 64, 0, 64, 0, 64};
    double t = 2.364624 * sqrt(8 * 0.25 / 7) / sqrt(8);
    assert_true(fabs(mb_adaptive_half_width(&random, alt, 8, 512) - t) < 1e-6);
    assert_true(fabs(mb_adaptive_half_width(&sobol, alt, 8, 512) - t * pow(8, -0.25)) < 1e-6);
    /* Equal mixed blocks (a lucky zero spread) still get the floor. */
    uint32_t equal[8] = {1, 1, 1, 1, 1, 1, 1, 1};
    assert_true(fabs(mb_adaptive_half_width(&sobol, equal, 8, 16) - 2.995732 / 16) < 1e-6);
}

/* Runs of one block each, contiguous from 0, batches doubling from samples_min; a texel whose
 * half-width never reaches the target stops exactly at samples_max. */
static void test_schedule(void **state)
{
    (void)state;
    mb_adaptive a = settings(1e-9, 16, 256);
    mb_adaptive_state s;
    mb_adaptive_start(&a, &s);
    uint32_t first, count, expect_first = 0, runs = 0, sizes[64];
    while (mb_adaptive_next_run(&a, &s, &first, &count)) {
        assert_int_equal(first, expect_first);
        assert_true(runs < 64);
        sizes[runs++] = count;
        expect_first += count;
        mb_adaptive_record(&a, &s, count / 2); /* half open */
    }
    assert_int_equal(s.rays, 256);
    assert_int_equal(s.open, 128);
    /* 8 blocks of 2, then 4 more blocks at each doubling: 4 of 4, 4 of 8, 4 of 16, 4 of 32. */
    const uint32_t expect[] = {2, 2, 2, 2, 2, 2, 2, 2, 4, 4, 4, 4, 8, 8, 8, 8, 16, 16, 16, 16, 32, 32, 32, 32};
    assert_int_equal(runs, sizeof expect / sizeof expect[0]);
    for (uint32_t i = 0; i < runs; ++i)
        assert_int_equal(sizes[i], expect[i]);
    assert_false(mb_adaptive_next_run(&a, &s, &first, &count));
    /* All open: stops at the first power of two T with 1/T <= E: E = 0.04 -> 32; all blocked
     * the same; and never before samples_min. */
    const struct { double e; int lo; uint32_t open_share, rays; } agree[] = {{0.04, 16, 1, 32}, {0.04, 16, 0, 32},
                                                                              {0.1, 16, 1, 16}, {0.1, 64, 1, 64}};
    for (size_t c = 0; c < sizeof agree / sizeof agree[0]; ++c) {
        mb_adaptive b = settings(agree[c].e, agree[c].lo, 1024);
        mb_adaptive_start(&b, &s);
        while (mb_adaptive_next_run(&b, &s, &first, &count))
            mb_adaptive_record(&b, &s, count * agree[c].open_share);
        assert_int_equal(s.rays, agree[c].rays);
        assert_int_equal(s.open, agree[c].rays * agree[c].open_share);
        assert_true(s.half_width <= agree[c].e);
    }
}

/* Disk of radius r centred at c, inside the square. */
typedef struct disk { float cx, cy, r; } disk;

static int in_disk(const disk *d, const float p[2])
{
    float dx = p[0] - d->cx, dy = p[1] - d->cy;
    return dx * dx + dy * dy < d->r * d->r;
}

/* One texel run through the real decision code with the sampler's points. */
static void run_texel(const mb_adaptive *a, const mb_sampler *smp, uint64_t texel, const disk *d,
                      mb_adaptive_state *s)
{
    mb_adaptive_start(a, s);
    uint32_t first, count;
    while (mb_adaptive_next_run(a, s, &first, &count)) {
        uint32_t open = 0;
        for (uint32_t i = first; i < first + count; ++i) {
            float p[2];
            smp->point(smp, texel, i, a->samples_max, p);
            open += (uint32_t)!in_disk(d, p);
        }
        mb_adaptive_record(a, s, open);
    }
}

/* The interval is honest: over texels with varied exact answers (disks of radius 0.02..0.45),
 * for sobol at least 95% of the estimates lie within their half-width (minus 5 binomial sigmas
 * of the count; measured 95.9-96.6% with the spread scaled for nets, 99.4% without), and the texels
 * that stopped below samples_max are within the target itself as often. For random rays the
 * t interval is exact for a fixed count, but stopping when it happens to be narrow (optional
 * stopping) lowers its coverage a little (measured 93.6-95.1%), so the bound there is 90%.
 * Results depend only on the texel's own outcomes: the same texel run twice gives the same
 * counts. */
static void test_interval_is_honest(void **state)
{
    (void)state;
    enum { TEXELS = 3000 };
    const mb_sampler_kind kinds[] = {MB_SAMPLER_SOBOL, MB_SAMPLER_RANDOM};
    const double targets[] = {0.05, 0.02, 0.01};
    for (size_t k = 0; k < 2; ++k)
        for (size_t e = 0; e < 3; ++e) {
            mb_sampler smp;
            mb_sampler_init(&smp, kinds[k], 99 + e);
            mb_adaptive a;
            mb_error err = {{0}};
            assert_int_equal(mb_adaptive_init(&a, targets[e], 16, 1024, kinds[k], &err), MB_OK);
            int outside = 0, outside_target = 0, stopped = 0;
            double rays = 0;
            for (uint64_t t = 0; t < TEXELS; ++t) {
                /* Radius and centre from the texel index (a low-discrepancy walk), disk inside. */
                float f = (float)((t * 0.6180339887) - floor(t * 0.6180339887));
                float g = (float)((t * 0.7548776662) - floor(t * 0.7548776662));
                disk d = {0, 0, 0.02f + 0.43f * f};
                d.cx = d.r + (1 - 2 * d.r) * g;
                d.cy = d.r + (1 - 2 * d.r) * (1 - g);
                double truth = 1 - 3.14159265358979323846 * d.r * d.r;
                mb_adaptive_state s, again;
                run_texel(&a, &smp, t, &d, &s);
                if (t % 97 == 0) {
                    run_texel(&a, &smp, t, &d, &again);
                    assert_int_equal(again.rays, s.rays);
                    assert_int_equal(again.open, s.open);
                }
                double err = fabs((double)s.open / s.rays - truth);
                outside += err > s.half_width;
                if (s.rays < a.samples_max) {
                    ++stopped;
                    outside_target += err > a.target;
                }
                rays += s.rays;
            }
            const double miss = kinds[k] == MB_SAMPLER_SOBOL ? 0.05 : 0.10;
            const double allowed = TEXELS * miss + 5 * sqrt(TEXELS * miss * (1 - miss));
            print_message("%s E %.2f: %d of %d outside their half-width, %d of %d stopped early outside E, "
                          "mean rays %.0f\n",
                          mb_sampler_name(kinds[k]), targets[e], outside, TEXELS, outside_target, stopped,
                          rays / TEXELS);
            if (outside > allowed)
                fail_msg("%s E %.2f: %d of %d texels outside their half-width (allowed %.0f)",
                         mb_sampler_name(kinds[k]), targets[e], outside, TEXELS, allowed);
            const double allowed_stopped = stopped * miss + 5 * sqrt(stopped * miss * (1 - miss) + 1);
            if (outside_target > allowed_stopped)
                fail_msg("%s E %.2f: %d of %d stopped texels off by more than E", mb_sampler_name(kinds[k]),
                         targets[e], outside_target, stopped);
        }
}

/* Easy texels stop early, hard ones take the rays: an unoccluded texel stops at the first
 * power of two past 1/E, a texel with a curved edge through it goes further. */
static void test_easy_stop_early_hard_go_on(void **state)
{
    (void)state;
    mb_sampler smp;
    mb_sampler_init(&smp, MB_SAMPLER_SOBOL, 5);
    mb_adaptive a = settings(0.01, 16, 1024);
    const disk empty = {0.5f, 0.5f, 0}, edge = {0.5f, 0.5f, 0.4f};
    double easy = 0, hard = 0;
    for (uint64_t t = 0; t < 200; ++t) {
        mb_adaptive_state s;
        run_texel(&a, &smp, t, &empty, &s);
        assert_int_equal(s.rays, 128); /* 1/128 = 0.0078 <= 0.01 < 1/64 */
        easy += s.rays;
        run_texel(&a, &smp, t, &edge, &s);
        hard += s.rays;
    }
    assert_true(hard > 1.2 * easy);
}

/* Through mb_bake: adaptive AO on the well agrees with the analytic answer within each texel's
 * half-width for at least 95% of texels (less 5 binomial sigmas), is deterministic across
 * threads and tiles, and reports rays and half-widths per texel. */
static void test_bake_adaptive_well(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    if (mb_fixture_well(1.0, 1.0, 128, &low, &high, &err) != MB_OK)
        fail_msg("%s", err.message);
    mb_bake_options o = mb_test_bake_options(48, 0);
    o.ao_distance = INFINITY; /* the well's exact AO is for an unlimited distance */
    o.sampler = MB_SAMPLER_SOBOL;
    o.ao_error = 0.03;
    mb_bake_result res, again;
    if (mb_bake(&low, &high, &o, &res, &err) != MB_OK)
        fail_msg("%s", err.message);
    o.threads = 1;
    o.tile_size = 13;
    if (mb_bake(&low, &high, &o, &again, &err) != MB_OK)
        fail_msg("%s", err.message);
    const size_t n = 48 * 48;
    assert_non_null(res.ao_rays);
    assert_non_null(res.ao_error);
    assert_memory_equal(res.signals[MB_SIG_AO], again.signals[MB_SIG_AO], n * sizeof(float));
    assert_memory_equal(res.ao_rays, again.ao_rays, n * sizeof(float));
    assert_int_equal(res.stats.samples_min, 16);
    assert_int_equal(res.stats.samples_max, 1024);
    double rays = 0;
    int outside = 0, valid = 0;
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 48; ++x) {
            size_t i = (size_t)y * 48 + x;
            if (!res.coverage[i] || res.miss[i])
                continue;
            ++valid;
            double px = ((x + 0.5) / 48 - 0.5) * 1.4, pz = ((y + 0.5) / 48 - 0.5) * 1.4;
            double v = mb_fixture_well_ao(1.0, 1.0, hypot(px, pz));
            /* 0.003: the fixtures' geometric allowance (bake_ao.c). */
            outside += fabs(res.signals[MB_SIG_AO][i] - v) > res.ao_error[i] + 0.003;
            uint32_t r = (uint32_t)res.ao_rays[i];
            assert_true(r >= 16 && r <= 1024 && !(r & (r - 1)));
            assert_true(res.ao_error[i] > 0 && (res.ao_error[i] <= 0.03 || r == 1024));
            rays += r;
        }
    assert_int_equal(valid, 48 * 48);
    assert_true(res.stats.rays_ao == (uint64_t)rays);
    const double allowed = valid * 0.05 + 5 * sqrt(valid * 0.05 * 0.95);
    print_message("well E 0.03: %d of %d outside the half-width, mean rays %.0f\n", outside, valid, rays / valid);
    if (outside > allowed)
        fail_msg("%d of %d texels outside their half-width (allowed %.0f)", outside, valid, allowed);
    mb_bake_result_free(&res);
    mb_bake_result_free(&again);
    /* Without ao_error there are no adaptive planes; invalid settings are usage errors. */
    o.ao_error = 0;
    if (mb_bake(&low, &high, &o, &res, &err) != MB_OK)
        fail_msg("%s", err.message);
    assert_null(res.ao_rays);
    mb_bake_result_free(&res);
    o.ao_error = 0.01;
    o.samples_max = 100;
    assert_int_equal(mb_bake(&low, &high, &o, &res, &err), MB_ERR_USAGE);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* Adaptive AO inside the pass plan: the plan's AO estimate is samples_max per covered texel (exact
 * when samples_min == samples_max, an upper bound otherwise), the AO pass's rays are the sum of
 * ao_rays, supersampled adaptive bakes give the same bits for 1 vs 2 threads and tile sizes 64
 * vs 7, and a bake without the AO signal traces no AO ray and has no adaptive planes. */
static void test_adaptive_in_the_plan(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_well(1.0, 1.0, 64, &low, &high, &err), &err);
    const int size = 24;
    const size_t n = (size_t)size * size;
    static const struct { int k, lo, hi; } cases[] = {{1, 64, 64}, {1, 16, 1024}, {2, 16, 256}, {3, 8, 128}};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; ++c) {
        mb_bake_options o = mb_test_bake_options(size, 0);
        o.ao_distance = INFINITY;
        o.supersample = cases[c].k;
        o.ao_error = 0.02;
        o.samples_min = cases[c].lo;
        o.samples_max = cases[c].hi;
        mb_bake_plan plan;
        mb_test_check(mb_bake_plan_passes(&low, &o, &plan, &err), &err);
        assert_int_equal(plan.pass_count, 2);
        assert_string_equal(plan.passes[1].name, "ao");
        assert_int_equal(plan.passes[1].estimated_rays, (uint64_t)n * (uint64_t)cases[c].hi);
        mb_bake_result res, again;
        mb_test_check(mb_bake(&low, &high, &o, &res, &err), &err);
        assert_int_equal(res.stats.covered_texels, n);
        assert_int_equal(res.stats.miss_texels, 0);
        uint64_t rays = 0;
        for (size_t i = 0; i < n; ++i)
            rays += (uint64_t)res.ao_rays[i];
        assert_int_equal(res.stats.passes[1].rays, rays);
        assert_int_equal(res.stats.rays_ao, rays);
        assert_true(rays >= (uint64_t)n * (uint64_t)cases[c].lo);
        assert_true(rays <= plan.passes[1].estimated_rays);
        if (cases[c].lo == cases[c].hi)
            assert_int_equal(rays, plan.passes[1].estimated_rays);
        o.threads = 1;
        o.tile_size = 7;
        mb_test_check(mb_bake(&low, &high, &o, &again, &err), &err);
        assert_memory_equal(res.signals[MB_SIG_AO], again.signals[MB_SIG_AO], n * sizeof(float));
        assert_memory_equal(res.ao_rays, again.ao_rays, n * sizeof(float));
        assert_memory_equal(res.ao_error, again.ao_error, n * sizeof(float));
        mb_bake_result_free(&res);
        mb_bake_result_free(&again);
    }
    /* No AO signal (a constant AO: nothing requested; or the normal map only): no AO pass, no AO
     * ray, no adaptive planes, though the adaptive settings are still checked. */
    static const mb_signal_set without_ao[] = {0, MB_SIGNAL_BIT(MB_SIG_NORMAL_X)};
    for (size_t c = 0; c < sizeof without_ao / sizeof without_ao[0]; ++c) {
        mb_bake_options o = mb_test_bake_options(size, 0);
        o.ao_error = 0.02;
        o.signals_given = 1;
        o.signals = without_ao[c];
        mb_bake_plan plan;
        mb_test_check(mb_bake_plan_passes(&low, &o, &plan, &err), &err);
        for (int i = 0; i < plan.pass_count; ++i)
            assert_string_not_equal(plan.passes[i].name, "ao");
        mb_bake_result res;
        mb_test_check(mb_bake(&low, &high, &o, &res, &err), &err);
        assert_int_equal(res.stats.rays_ao, 0);
        assert_int_equal(res.stats.scene_built, without_ao[c] != 0);
        assert_null(res.ao_rays);
        assert_null(res.ao_error);
        assert_null(res.signals[MB_SIG_AO]);
        mb_bake_result_free(&res);
        o.samples_min = 12;
        assert_int_equal(mb_bake(&low, &high, &o, &res, &err), MB_ERR_USAGE);
    }
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_init_validates),
        cmocka_unit_test(test_half_width_formula),
        cmocka_unit_test(test_schedule),
        cmocka_unit_test(test_interval_is_honest),
        cmocka_unit_test(test_easy_stop_early_hard_go_on),
        cmocka_unit_test(test_bake_adaptive_well),
        cmocka_unit_test(test_adaptive_in_the_plan),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
