/* bake_denoise.c - the texel-space denoiser (bake/denoise.c): an open plane stays exactly 1; a
 * texel never takes a value from another UV island, even where the two islands' hits are
 * continuous on the surface; the same bits for any thread count and tile size; on the
 * analytic well and trench, 16 rays and the filter beat 64 raw rays with no bias beyond noise;
 * islands are labelled by shared UV edges; the plan lists the filter only when it runs;
 * thickness, filtered by its own values and variance, stays within noise on a slab and keeps a
 * rib's step that AO's weights smear. */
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
            g.position[0][i] = (float)x, g.position[2][i] = (float)y;
            g.normal[1][i] = 1.0f;
            g.triangle[i] = right ? 2 + (uint32_t)(y & 1) : (uint32_t)(y & 1);
            ao[i] = right ? 0.2f : 1.0f;
            valid[i] = 1;
        }
    mb_denoise_set set = {{ao}, 1, NULL};
    assert_int_equal(mb_denoise_run(&set, 1, valid, NULL, 4, &g, &low, NULL, 2, &err), MB_OK);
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

/* Options of a bake of the given signals on 2 threads (callers change the rest). */
static mb_bake_options signal_options(int size, int samples, int denoise, mb_signal_set signals, uint64_t seed)
{
    mb_bake_options o = mb_test_bake_options(size, samples);
    o.denoise = denoise ? MB_DENOISE_ON : MB_DENOISE_OFF;
    o.threads = 2;
    o.signals_given = 1;
    o.signals = signals;
    o.seed = seed;
    return o;
}

static mb_bake_result bake_with(const mb_mesh *low, const mb_mesh *high, const mb_bake_options *o)
{
    mb_bake_result r;
    mb_error err;
    mb_test_check(mb_bake(low, high, o, &r, &err), &err);
    return r;
}

static mb_bake_result bake_bent(const mb_mesh *low, const mb_mesh *high, int size, int samples, int denoise,
                                mb_signal_set signals, double ao_distance, uint64_t seed)
{
    mb_bake_options o = signal_options(size, samples, denoise, signals, seed);
    o.ao_distance = ao_distance;
    return bake_with(low, high, &o);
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

/* ---------------------------------------------------------------- thickness */

/* A 32^2 thickness bake (with AO too when with_ao) at D = distance. */
static mb_bake_result bake_thickness_of(const mb_mesh *low, const mb_mesh *high, int samples, int denoise,
                                        int threads, int tile, double distance, uint64_t seed, int with_ao)
{
    mb_bake_options o = signal_options(
        32, samples, denoise, MB_SIGNAL_BIT(MB_SIG_THICKNESS) | (with_ao ? MB_SIGNAL_BIT(MB_SIG_AO) : 0), seed);
    o.threads = threads;
    o.tile_size = tile;
    o.thickness_distance = distance;
    return bake_with(low, high, &o);
}

/* bake_thickness_of with AO. */
static mb_bake_result bake_thickness(const mb_mesh *low, const mb_mesh *high, int samples, int denoise, int threads,
                                     int tile, double distance, uint64_t seed)
{
    return bake_thickness_of(low, high, samples, denoise, threads, tile, distance, seed, 1);
}

/* RMSE of r's thickness against want (a plane, or the constant c when want is NULL) over the
 * valid texels whose column x satisfies |x + 0.5 - edge| >= margin for both edges (in texels;
 * margin 0: all), and the largest |error| among them into *worst. */
static double thickness_error(const mb_bake_result *r, const float *want, double c, const double edges[2],
                              double margin, double *worst)
{
    double se = 0, w = 0;
    size_t n = 0;
    for (int y = 0; y < r->height; ++y)
        for (int x = 0; x < r->width; ++x) {
            const size_t i = (size_t)y * (size_t)r->width + (size_t)x;
            if (!r->coverage[i] || r->miss[i])
                continue;
            if (edges && (fabs(x + 0.5 - edges[0]) < margin || fabs(x + 0.5 - edges[1]) < margin))
                continue;
            double e = r->signals[MB_SIG_THICKNESS][i] - (want ? want[i] : c);
            se += e * e, n++;
            w = fmax(w, fabs(e));
        }
    assert_true(n > 0);
    if (worst)
        *worst = w;
    return sqrt(se / (double)n);
}

/* A slab of constant thickness t: 16 rays and the filter stay within noise of the exact mean
 * chord 2t - t^2 / D everywhere and beat 16 raw rays' RMSE; the same bits for 1 or 2 threads
 * and any tile size. */
static void test_thickness_slab_denoised(void **state)
{
    (void)state;
    mb_mesh low, high;
    mb_error err;
    const double t = 0.05, D = 0.5, exact = (2 * t - t * t / D) / D;
    mb_test_check(mb_fixture_slab(t, &low, &high, &err), &err);
    mb_bake_result d = bake_thickness(&low, &high, 16, 1, 2, 64, D, 7);
    mb_bake_result d1 = bake_thickness(&low, &high, 16, 1, 1, 7, D, 7);
    mb_bake_result raw = bake_thickness(&low, &high, 16, 0, 2, 64, D, 7);
    assert_int_equal(d.stats.denoise, MB_DENOISE_ON);
    assert_memory_equal(d.signals[MB_SIG_THICKNESS], d1.signals[MB_SIG_THICKNESS], sizeof(float) * 32 * 32);
    assert_memory_not_equal(d.signals[MB_SIG_THICKNESS], raw.signals[MB_SIG_THICKNESS], sizeof(float) * 32 * 32);
    double worst_d, worst_raw;
    double rmse_d = thickness_error(&d, NULL, exact, NULL, 0, &worst_d);
    double rmse_raw = thickness_error(&raw, NULL, exact, NULL, 0, &worst_raw);
    double mean = 0;
    for (size_t i = 0; i < 32 * 32; ++i)
        mean += d.signals[MB_SIG_THICKNESS][i] / (32.0 * 32.0);
    print_message("slab: thickness 16 rays + denoise RMSE %.5f (worst %.5f, mean %.5f), 16 raw %.5f (worst %.5f), "
                  "exact %.5f\n", rmse_d, worst_d, mean, rmse_raw, worst_raw, exact);
    /* Measured at seeds 1-9: RMSE 0.15x-0.24x raw 16's (0.022), worst |error| 0.012-0.020, map
     * mean within 0.0022 of exact (the filter weighs down the chords' long upper tail a little). */
    assert_true(rmse_d < 0.5 * rmse_raw);
    assert_true(worst_d < 0.05);
    assert_true(fabs(mean - exact) < 0.005);
    /* Its own set: AO beside it changes nothing, and without AO it is still filtered. */
    mb_bake_result alone = bake_thickness_of(&low, &high, 16, 1, 2, 64, D, 7, 0);
    assert_int_equal(alone.stats.denoise, MB_DENOISE_ON);
    assert_memory_equal(alone.signals[MB_SIG_THICKNESS], d.signals[MB_SIG_THICKNESS], sizeof(float) * 32 * 32);
    mb_bake_result_free(&alone);
    mb_bake_result_free(&d);
    mb_bake_result_free(&d1);
    mb_bake_result_free(&raw);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* A rib behind a flat face: the top face, its normals and its AO (exactly 1) are the same over
 * the rib and beside it, so AO's weights average straight across the thickness step; thickness's
 * own weights keep it. Against a 1024-ray bake. */
static void test_thickness_rib_keeps_step(void **state)
{
    (void)state;
    mb_mesh low, high;
    mb_error err;
    const double D = 0.2;
    mb_test_check(mb_fixture_ribbed_slab(0.02, 0.06, -0.125, 0.125, &low, &high, &err), &err);
    const double edges[2] = {12.0, 20.0}; /* x = -0.125 and 0.125 in texel columns of 32 */
    mb_bake_result ref = bake_thickness(&low, &high, 1024, 0, 2, 64, D, 99);
    mb_bake_result d = bake_thickness(&low, &high, 16, 1, 2, 64, D, 7);
    mb_bake_result raw = bake_thickness(&low, &high, 16, 0, 2, 64, D, 7);
    /* The same raw planes filtered with AO's weights: the guides of a flat face (the texel
     * centres, normal +Y, one island) and the AO as the set's first plane. */
    mb_bake_result by_ao = bake_thickness(&low, &high, 16, 0, 2, 64, D, 7);
    mb_denoise_guides g;
    assert_int_equal(mb_denoise_guides_alloc(&g, 32, 32, &err), MB_OK);
    uint8_t valid[32 * 32];
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            const size_t i = (size_t)y * 32 + (size_t)x;
            g.position[0][i] = (float)((x + 0.5) / 32 - 0.5);
            g.position[2][i] = (float)((y + 0.5) / 32 - 0.5);
            g.normal[1][i] = 1.0f;
            g.triangle[i] = 0;
            valid[i] = by_ao.coverage[i] && !by_ao.miss[i];
            assert_true(by_ao.signals[MB_SIG_AO][i] == 1.0f);
        }
    mb_denoise_set set = {{by_ao.signals[MB_SIG_AO], by_ao.signals[MB_SIG_THICKNESS]}, 2, NULL};
    assert_int_equal(mb_denoise_run(&set, 1, valid, NULL, 16, &g, &low, NULL, 2, &err), MB_OK);
    mb_denoise_guides_free(&g);
    const float *want = ref.signals[MB_SIG_THICKNESS];
    double far_d, far_ao, far_raw;
    double rmse_d = thickness_error(&d, want, 0, NULL, 0, NULL);
    double rmse_raw = thickness_error(&raw, want, 0, NULL, 0, NULL);
    double rmse_ao = thickness_error(&by_ao, want, 0, NULL, 0, NULL);
    thickness_error(&d, want, 0, edges, 2.0, &far_d);
    thickness_error(&by_ao, want, 0, edges, 2.0, &far_ao);
    thickness_error(&raw, want, 0, edges, 2.0, &far_raw);
    print_message("rib: thickness RMSE 16 + denoise %.5f, 16 + AO's weights %.5f, 16 raw %.5f; worst |error| "
                  "2+ texels from the step: %.5f, %.5f, raw %.5f\n",
                  rmse_d, rmse_ao, rmse_raw, far_d, far_ao, far_raw);
    /* The step is 0.30 (0.19 beside the rib, 0.49 over it). Measured at seeds 1-9: RMSE 0.37x-0.41x
     * raw 16's, AO's weights 3x raw 16's; worst |error| two texels or more from the step 0.022-0.041,
     * AO's weights 0.131-0.135 (the step smeared over the kernel's reach), raw 0.072-0.082. */
    assert_true(rmse_d < 0.6 * rmse_raw);
    assert_true(rmse_ao > 2.0 * rmse_raw);
    assert_true(far_d < 0.06);
    assert_true(far_ao > 0.1);
    mb_bake_result_free(&ref);
    mb_bake_result_free(&d);
    mb_bake_result_free(&raw);
    mb_bake_result_free(&by_ao);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* The taps' exp(-x) stays within 2 ulp (4.5e-16 relative) of libm's up to the cut at 40, and is exactly 1
 * at 0 (so an open plane's weights are the kernel's). */
static void test_tap_exp(void **state)
{
    (void)state;
    assert_true(mb_denoise_exp_neg(0.0) == 1.0);
    double worst = 0;
    for (int k = 0; k <= 400000; ++k) {
        const double x = 40.0 * k / 400000.0, e = exp(-x);
        worst = fmax(worst, fabs(mb_denoise_exp_neg(x) - e) / e);
    }
    print_message("tap exp: worst relative error %.3g over [0, 40]\n", worst);
    assert_true(worst < 4.5e-16); /* measured 3.2e-16 */
    assert_true(mb_denoise_exp_neg(40.5) == 0.0);
}

/* The AVX2 taps give the portable taps' bits, on guides that exercise every term: two islands,
 * folds (normals apart), steps in position, uncovered texels, two sets (AO-like binomial, and a
 * plane with its own variance), and widths that leave texels to the portable path at each end. */
static void test_vector_taps_same_bits(void **state)
{
    (void)state;
    mb_mesh low;
    two_islands(&low);
    mb_error err;
    for (int W = 29; W <= 40; W += 11) {
        const int H = 24;
        const size_t n = (size_t)W * H;
        mb_denoise_guides g;
        assert_int_equal(mb_denoise_guides_alloc(&g, W, H, &err), MB_OK);
        float *planes[2][4];
        float *variance = malloc(n * sizeof(float));
        uint8_t *valid = malloc(n);
        for (int k = 0; k < 2; ++k)
            for (int c = 0; c < 4; ++c)
                planes[k][c] = malloc(n * sizeof(float));
        uint32_t h = 12345;
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                const size_t i = (size_t)y * (size_t)W + (size_t)x;
                double u = x / 8.0, v = y / 8.0;
                g.position[0][i] = (float)(u + (x > W / 2 ? 0.3 : 0.0)); /* a step */
                g.position[1][i] = (float)(0.2 * sin(u * 3) * cos(v * 2));
                g.position[2][i] = (float)v;
                double nx = 0.6 * cos(u * 3) * cos(v * 2), nz = -0.4 * sin(u * 3) * sin(v * 2), ny = 1.0;
                if (y == 9)
                    ny = -1.0; /* a fold */
                double len = sqrt(nx * nx + ny * ny + nz * nz);
                g.normal[0][i] = (float)(nx / len), g.normal[1][i] = (float)(ny / len), g.normal[2][i] = (float)(nz / len);
                g.triangle[i] = y < H / 2 ? (uint32_t)(x & 1) : 2 + (uint32_t)(x & 1);
                valid[i] = (x * 7 + y * 3) % 11 != 0;
                for (int k = 0; k < 2; ++k)
                    for (int c = 0; c < 4; ++c) {
                        h = h * 1664525u + 1013904223u;
                        planes[k][c][i] = (float)((h >> 8) / 16777216.0) * (c == 0 && x % 5 == 0 ? 0.0f : 1.0f);
                    }
                h = h * 1664525u + 1013904223u;
                variance[i] = (x + y) % 13 == 0 ? 0.0f : (float)((h >> 8) / 16777216.0 * 0.01);
            }
        float *result[2][2][4];
        for (int portable = 0; portable < 2; ++portable) {
            mb_denoise_set sets[2] = {{{0}, 4, NULL}, {{0}, 1, variance}};
            for (int k = 0; k < 2; ++k)
                for (int c = 0; c < sets[k].count; ++c) {
                    result[portable][k][c] = malloc(n * sizeof(float));
                    memcpy(result[portable][k][c], planes[k][c], n * sizeof(float));
                    sets[k].planes[c] = result[portable][k][c];
                }
            mb_denoise_params params;
            mb_denoise_default_params(&params);
            params.portable = portable;
            /* the island labels are rewritten by a run: start each run from the same triangles */
            for (size_t i = 0; i < n; ++i)
                g.triangle[i] = (i / (size_t)W) < (size_t)H / 2 ? (uint32_t)((i % (size_t)W) & 1)
                                                               : 2 + (uint32_t)((i % (size_t)W) & 1);
            assert_int_equal(mb_denoise_run(sets, 2, valid, NULL, 16, &g, &low, &params, 2, &err), MB_OK);
        }
        size_t changed = 0;
        for (int k = 0; k < 2; ++k)
            for (int c = 0; c < (k ? 1 : 4); ++c) {
                assert_memory_equal(result[0][k][c], result[1][k][c], n * sizeof(float));
                for (size_t i = 0; i < n; ++i)
                    changed += result[0][k][c][i] != planes[k][c][i];
                free(result[0][k][c]);
                free(result[1][k][c]);
            }
        assert_true(changed > n); /* the filter did something */
        for (int k = 0; k < 2; ++k)
            for (int c = 0; c < 4; ++c)
                free(planes[k][c]);
        free(variance);
        free(valid);
        mb_denoise_guides_free(&g);
    }
    mb_mesh_free(&low);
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
    /* Thickness brings its own variance: filtered without AO. */
    o.signals = MB_SIGNAL_BIT(MB_SIG_THICKNESS);
    assert_int_equal(mb_bake_plan_passes(&low, &o, &plan, &err), MB_OK);
    assert_string_equal(plan.passes[plan.pass_count - 1].name, MB_DENOISE_PASS_NAME);
    assert_true(plan.passes[plan.pass_count - 1].signals == MB_SIGNAL_BIT(MB_SIG_THICKNESS));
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
        cmocka_unit_test(test_bent_normal_denoised),   cmocka_unit_test(test_thickness_slab_denoised),
        cmocka_unit_test(test_thickness_rib_keeps_step), cmocka_unit_test(test_tap_exp),
        cmocka_unit_test(test_vector_taps_same_bits),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
