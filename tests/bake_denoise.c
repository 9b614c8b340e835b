/* bake_denoise.c - the texel-space denoiser (bake/denoise.c): an open plane stays exactly 1; a
 * texel never takes a value from another UV island, even where the two islands' hits are
 * continuous on the surface; the same bits for any thread count and tile size; on the
 * analytic well and trench, 16 rays and the filter beat 64 raw rays with no bias beyond noise;
 * islands are labelled by shared UV edges; the plan lists the filter only when it runs. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "bake/denoise.h"
#include "fixtures/fixtures.h"
#include "maskbake.h"
#include "mesh/uv_islands.h"
#include "test_util.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static mb_bake_result bake(const mb_mesh *low, const mb_mesh *high, int size, int samples, int denoise,
                           int threads, int tile, double ao_distance)
{
    mb_bake_options o = mb_test_bake_options(size, samples);
    o.denoise = denoise ? MB_DENOISE_ON : MB_DENOISE_OFF;
    o.threads = threads;
    o.tile_size = tile;
    o.ao_distance = ao_distance;
    mb_bake_result r;
    mb_error err;
    assert_int_equal(mb_bake(low, high, &o, &r, &err), MB_OK);
    return r;
}

static void test_open_plane_stays_one(void **state)
{
    (void)state;
    mb_mesh low, high;
    mb_error err;
    assert_int_equal(mb_fixture_plane(8, &low, &high, &err), MB_OK);
    mb_bake_result r = bake(&low, &high, 32, 16, 1, 2, 64, 0);
    assert_int_equal(r.stats.denoise, MB_DENOISE_ON);
    size_t valid = 0;
    for (size_t i = 0; i < 32 * 32; ++i)
        if (r.coverage[i] && !r.miss[i]) {
            assert_true(r.signals[MB_SIG_AO][i] == 1.0f);
            valid++;
        }
    assert_int_equal(valid, 32 * 32);
    mb_bake_result_free(&r);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* Two quads side by side in UV, u in [0, 0.5) and [0.5 + 1e-6, 1], each its own island (no UV
 * edge in common), over one continuous flat surface: only the island rule keeps them apart. */
static void two_islands(mb_mesh *m)
{
    memset(m, 0, sizeof *m);
    mb_error err;
    assert_int_equal(mb_mesh_alloc(m, 8, 4, 0, 0, 1, &err), MB_OK);
    const double xs[4] = {0, 0.5, 0.5, 1};
    for (int q = 0; q < 2; ++q)
        for (int c = 0; c < 4; ++c) {
            double *p = m->positions + 3 * (4 * q + c);
            p[0] = xs[2 * q + (c & 1)];
            p[1] = 0;
            p[2] = c >> 1;
        }
    static const uint32_t quad[6] = {0, 2, 1, 1, 2, 3};
    for (int q = 0; q < 2; ++q)
        for (int k = 0; k < 6; ++k) {
            uint32_t v = 4 * (uint32_t)q + quad[k];
            m->indices[6 * q + k] = v;
            const double *p = m->positions + 3 * v;
            m->uvs[12 * q + 2 * k] = (float)(q == 1 && p[0] == 0.5 ? 0.5 + 1e-6 : p[0]);
            m->uvs[12 * q + 2 * k + 1] = (float)p[2];
        }
}

static void test_islands_never_mix(void **state)
{
    (void)state;
    mb_mesh low;
    two_islands(&low);
    uint32_t island[4], count;
    mb_error err;
    assert_int_equal(mb_mesh_uv_islands(&low, island, &count, &err), MB_OK);
    assert_int_equal(count, 2);
    assert_int_equal(island[0], island[1]);
    assert_int_equal(island[2], island[3]);
    assert_int_not_equal(island[0], island[2]);

    const int W = 32, H = 8;
    mb_denoise_guides g;
    assert_int_equal(mb_denoise_guides_alloc(&g, W, H, &err), MB_OK);
    float *ao = malloc(sizeof(float) * W * H);
    uint8_t *valid = malloc((size_t)W * H);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            size_t i = (size_t)y * W + (size_t)x;
            int right = x >= W / 2;
            /* a continuous surface: positions step one texel, normals all up */
            g.position[3 * i] = (float)x, g.position[3 * i + 2] = (float)y;
            g.normal[3 * i + 1] = 1.0f;
            g.triangle[i] = right ? 2 + (uint32_t)(y & 1) : (uint32_t)(y & 1);
            ao[i] = right ? 0.2f : 1.0f;
            valid[i] = 1;
        }
    float *planes[1] = {ao};
    assert_int_equal(mb_denoise_run(planes, 1, valid, NULL, 4, &g, &low, NULL, 2, &err), MB_OK);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x)
            assert_true(ao[(size_t)y * W + (size_t)x] == (x >= W / 2 ? 0.2f : 1.0f));
    free(ao);
    free(valid);
    mb_denoise_guides_free(&g);
    mb_mesh_free(&low);
}

static void test_same_bits_any_threads_and_tiles(void **state)
{
    (void)state;
    mb_mesh low, high;
    mb_error err;
    assert_int_equal(mb_fixture_well(1.0, 1.0, 64, &low, &high, &err), MB_OK);
    mb_bake_result a = bake(&low, &high, 48, 16, 1, 1, 64, INFINITY);
    mb_bake_result b = bake(&low, &high, 48, 16, 1, 2, 7, INFINITY);
    mb_bake_result raw = bake(&low, &high, 48, 16, 0, 2, 64, INFINITY);
    assert_memory_equal(a.signals[MB_SIG_AO], b.signals[MB_SIG_AO], sizeof(float) * 48 * 48);
    assert_memory_not_equal(a.signals[MB_SIG_AO], raw.signals[MB_SIG_AO], sizeof(float) * 48 * 48);
    mb_bake_result_free(&a);
    mb_bake_result_free(&b);
    mb_bake_result_free(&raw);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* RMSE and bias against the closed form at each texel centre (the floor under (u, v) as
 * fixtures.h lays it out), over valid texels; centre_bias over those within 0.1 of the axis. */
static void errors(const mb_bake_result *r, int well, double *rmse, double *bias, double *centre_bias)
{
    const int W = r->width;
    double se = 0, sum = 0, centre = 0;
    size_t n = 0, nc = 0;
    for (int y = 0; y < W; ++y)
        for (int x = 0; x < W; ++x) {
            size_t i = (size_t)y * (size_t)W + (size_t)x;
            if (!r->coverage[i] || r->miss[i])
                continue;
            double u = (x + 0.5) / W, v = (y + 0.5) / W, exact, d = INFINITY;
            if (well) {
                double px = (u - 0.5) * 1.4, pz = (v - 0.5) * 1.4;
                d = hypot(px, pz);
                exact = mb_fixture_well_ao(1.0, 1.0, d);
            } else {
                exact = mb_fixture_trench_ao(1.0, 1.0, (u - 0.5) * 0.9);
            }
            double e = r->signals[MB_SIG_AO][i] - exact;
            se += e * e, sum += e, n++;
            if (d < 0.1)
                centre += e, nc++;
        }
    *rmse = sqrt(se / (double)n);
    *bias = sum / (double)n;
    *centre_bias = nc ? centre / (double)nc : 0;
}

static void analytic_case(int well)
{
    mb_mesh low, high;
    mb_error err;
    if (well)
        assert_int_equal(mb_fixture_well(1.0, 1.0, 128, &low, &high, &err), MB_OK);
    else
        assert_int_equal(mb_fixture_trench(1.0, 1.0, 200.0, &low, &high, &err), MB_OK);
    double rmse16, bias16, c16, rmse64, bias64, c64;
    mb_bake_result d = bake(&low, &high, 96, 16, 1, 2, 64, INFINITY);
    mb_bake_result raw = bake(&low, &high, 96, 64, 0, 2, 64, INFINITY);
    errors(&d, well, &rmse16, &bias16, &c16);
    errors(&raw, well, &rmse64, &bias64, &c64);
    print_message("%s: 16 rays + denoise RMSE %.5f bias %+.5f centre %+.5f; 64 raw RMSE %.5f\n",
                  well ? "well" : "trench", rmse16, bias16, c16, rmse64);
    /* Measured (bench_denoise --quick, 128^2): 0.46x (well) and 0.30x (trench) the RMSE of raw
     * 64; asserted below 0.75x. */
    assert_true(rmse16 < 0.75 * rmse64);
    /* No bias beyond noise. Measured at seed 7: map bias -0.0002 on both, the well's centre
     * +0.006 (the filter averages over the AO's maximum there); bounds 0.005 and 0.025. */
    assert_true(fabs(bias16) < 0.005);
    assert_true(fabs(c16) < 0.025);
    mb_bake_result_free(&d);
    mb_bake_result_free(&raw);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

static void test_well_beats_raw(void **state)
{
    (void)state;
    analytic_case(1);
}

static void test_trench_beats_raw(void **state)
{
    (void)state;
    analytic_case(0);
}

/* RMS angle (radians) between the bent normals of r and ref (or +Z, ref NULL) over r's valid
 * texels; each of r's must be unit length (the filter renormalises). */
static double bent_rms_angle(const mb_bake_result *r, const mb_bake_result *ref)
{
    double se = 0;
    size_t n = 0;
    for (size_t i = 0; i < (size_t)r->width * (size_t)r->height; ++i) {
        if (!r->coverage[i] || r->miss[i])
            continue;
        double a[3], b[3] = {0, 0, 1}, la = 0, dot = 0;
        for (int c = 0; c < 3; ++c) {
            a[c] = 2.0 * r->signals[MB_SIG_BENT_NORMAL_X + c][i] - 1.0;
            la += a[c] * a[c];
            if (ref)
                b[c] = 2.0 * ref->signals[MB_SIG_BENT_NORMAL_X + c][i] - 1.0;
        }
        assert_true(fabs(sqrt(la) - 1.0) < 1e-5);
        double lb = sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
        for (int c = 0; c < 3; ++c)
            dot += a[c] * b[c] / (sqrt(la) * lb);
        double angle = acos(fmin(1.0, fmax(-1.0, dot)));
        se += angle * angle, n++;
    }
    assert_true(n > 0);
    return sqrt(se / (double)n);
}

static mb_bake_result bake_bent(const mb_mesh *low, const mb_mesh *high, int size, int samples, int denoise,
                                mb_signal_set signals, double ao_distance, uint64_t seed)
{
    mb_bake_options o = mb_test_bake_options(size, samples);
    o.denoise = denoise ? MB_DENOISE_ON : MB_DENOISE_OFF;
    o.threads = 2;
    o.ao_distance = ao_distance;
    o.signals_given = 1;
    o.signals = signals;
    o.seed = seed;
    mb_bake_result r;
    mb_error err;
    mb_test_check(mb_bake(low, high, &o, &r, &err), &err);
    return r;
}

/* The bent normal is estimated by the AO rays and filtered with AO's weights, as a vector: on an
 * open plane (exact bent normal: the normal, +Z in tangent space) and in the well (against a
 * 1024-ray bake), 16 rays and the filter beat 64 raw rays, and every texel stays unit length. */
static void test_bent_normal_denoised(void **state)
{
    (void)state;
    const mb_signal_set bent = MB_SIGNAL_BIT(MB_SIG_BENT_NORMAL_X) | MB_SIGNAL_BIT(MB_SIG_BENT_NORMAL_Y) |
                               MB_SIGNAL_BIT(MB_SIG_BENT_NORMAL_Z);
    mb_mesh low, high;
    mb_error err;
    assert_int_equal(mb_fixture_plane(8, &low, &high, &err), MB_OK);
    mb_bake_result d = bake_bent(&low, &high, 32, 16, 1, bent | MB_SIGNAL_BIT(MB_SIG_AO), 0, 7);
    mb_bake_result raw = bake_bent(&low, &high, 32, 64, 0, bent | MB_SIGNAL_BIT(MB_SIG_AO), 0, 7);
    double a16 = bent_rms_angle(&d, NULL), a64 = bent_rms_angle(&raw, NULL);
    print_message("plane: bent normal RMS angle 16 rays + denoise %.4f, 64 raw %.4f\n", a16, a64);
    /* Measured at seeds 1-6: 0.30x-0.48x the raw 64's angle (0.0040-0.0041 rad); asserted below 0.75x. */
    assert_true(a16 < 0.75 * a64);
    mb_bake_result_free(&d);
    mb_bake_result_free(&raw);
    mb_mesh_free(&low);
    mb_mesh_free(&high);

    assert_int_equal(mb_fixture_well(1.0, 1.0, 128, &low, &high, &err), MB_OK);
    mb_bake_result ref = bake_bent(&low, &high, 64, 1024, 0, bent | MB_SIGNAL_BIT(MB_SIG_AO), INFINITY, 99);
    d = bake_bent(&low, &high, 64, 16, 1, bent | MB_SIGNAL_BIT(MB_SIG_AO), INFINITY, 7);
    raw = bake_bent(&low, &high, 64, 64, 0, bent | MB_SIGNAL_BIT(MB_SIG_AO), INFINITY, 7);
    a16 = bent_rms_angle(&d, &ref), a64 = bent_rms_angle(&raw, &ref);
    print_message("well: bent normal RMS angle 16 rays + denoise %.4f, 64 raw %.4f\n", a16, a64);
    /* Measured at seeds 1-6: 0.44x-0.51x the raw 64's angle (0.040 rad); asserted below 0.75x. */
    assert_true(a16 < 0.75 * a64);
    /* One component asked for: the others are filtered alongside (scratch planes), so the one
     * written is the denoised vector's. */
    mb_bake_result z = bake_bent(&low, &high, 64, 16, 1, MB_SIGNAL_BIT(MB_SIG_BENT_NORMAL_Z) | MB_SIGNAL_BIT(MB_SIG_AO),
                                 INFINITY, 7);
    for (size_t i = 0; i < 64 * 64; ++i)
        if (d.coverage[i] && !d.miss[i])
            assert_true(z.signals[MB_SIG_BENT_NORMAL_Z][i] == d.signals[MB_SIG_BENT_NORMAL_Z][i]);
    mb_bake_result_free(&z);
    mb_bake_result_free(&ref);
    mb_bake_result_free(&d);
    mb_bake_result_free(&raw);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

static void test_plan_and_refusals(void **state)
{
    (void)state;
    mb_mesh low, high;
    mb_error err;
    assert_int_equal(mb_fixture_plane(4, &low, &high, &err), MB_OK);
    mb_bake_options o = mb_test_bake_options(16, 4);
    mb_bake_plan plan;
    assert_int_equal(mb_bake_plan_passes(&low, &o, &plan, &err), MB_OK);
    for (int i = 0; i < plan.pass_count; ++i)
        assert_string_not_equal(plan.passes[i].name, MB_DENOISE_PASS_NAME);
    o.denoise = MB_DENOISE_ON;
    assert_int_equal(mb_bake_plan_passes(&low, &o, &plan, &err), MB_OK);
    assert_string_equal(plan.passes[plan.pass_count - 1].name, MB_DENOISE_PASS_NAME);
    assert_int_equal(plan.passes[plan.pass_count - 1].estimated_rays, 0);
    /* Without AO there is nothing to filter: no entry, and the bake says it did not run. */
    o.signals_given = 1;
    o.signals = MB_SIGNAL_BIT(MB_SIG_CURVATURE);
    assert_int_equal(mb_bake_plan_passes(&low, &o, &plan, &err), MB_OK);
    for (int i = 0; i < plan.pass_count; ++i)
        assert_string_not_equal(plan.passes[i].name, MB_DENOISE_PASS_NAME);
    mb_bake_result r;
    assert_int_equal(mb_bake(&low, &high, &o, &r, &err), MB_OK);
    assert_int_equal(r.stats.denoise, MB_DENOISE_OFF);
    mb_bake_result_free(&r);
    o.signals_given = 0;
    o.shard_count = 2, o.shard_index = 1;
    assert_int_equal(mb_bake_plan_passes(&low, &o, &plan, &err), MB_ERR_USAGE);
    o.shard_count = 0, o.shard_index = 0;
    o.denoise = (mb_denoise_mode)7;
    assert_int_equal(mb_bake_plan_passes(&low, &o, &plan, &err), MB_ERR_USAGE);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_open_plane_stays_one),    cmocka_unit_test(test_islands_never_mix),
        cmocka_unit_test(test_same_bits_any_threads_and_tiles), cmocka_unit_test(test_well_beats_raw),
        cmocka_unit_test(test_trench_beats_raw),        cmocka_unit_test(test_plan_and_refusals),
        cmocka_unit_test(test_bent_normal_denoised),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
