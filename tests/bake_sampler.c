/* bake_sampler.c - the counter-based random stream and the cosine-weighted hemisphere mapping. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "bake/ao.h"
#include "bake/sampler.h"

#include <math.h>
#include <string.h>

/* Pure function of its key; any changed key component changes the output. */
static void test_hash_keys(void **state)
{
    (void)state;
    uint64_t h = mb_hash4(1, 2, 3, 4);
    assert_true(h == mb_hash4(1, 2, 3, 4));
    assert_true(h != mb_hash4(0, 2, 3, 4));
    assert_true(h != mb_hash4(1, 3, 3, 4));
    assert_true(h != mb_hash4(1, 2, 4, 4));
    assert_true(h != mb_hash4(1, 2, 3, 5));
    assert_true(mb_hash4(0, 1, 2, 0) != mb_hash4(0, 2, 1, 0)); /* keys are not symmetric */
    /* Each output bit is set about half the time over consecutive texels. */
    int ones[64] = {0};
    const int n = 20000;
    for (int t = 0; t < n; ++t) {
        uint64_t v = mb_hash4(7, (uint64_t)t, 0, 0);
        for (int b = 0; b < 64; ++b)
            ones[b] += (int)((v >> b) & 1);
    }
    for (int b = 0; b < 64; ++b)
        assert_true(fabs(ones[b] / (double)n - 0.5) < 5 * 0.5 / sqrt(n));
}

/* Uniform floats in [0, 1) with the right mean and variance, and the sampler's 2-D points. */
static void test_uniform_and_points(void **state)
{
    (void)state;
    mb_sampler s;
    mb_sampler_init(&s, MB_SAMPLER_RANDOM, 42);
    const int n = 100000;
    double m[2] = {0, 0}, v[2] = {0, 0}, uv_cross = 0;
    for (int i = 0; i < n; ++i) {
        float p[2];
        s.point(&s, (uint64_t)(i / 64), (uint32_t)(i % 64), 64, p);
        for (int c = 0; c < 2; ++c) {
            assert_true(p[c] >= 0.0f && p[c] < 1.0f);
            m[c] += p[c];
            v[c] += (p[c] - 0.5) * (p[c] - 0.5);
        }
        uv_cross += (p[0] - 0.5) * (p[1] - 0.5);
        float u = mb_uniform(42, (uint64_t)i, 1, 2);
        assert_true(u >= 0.0f && u < 1.0f);
    }
    for (int c = 0; c < 2; ++c) {
        assert_true(fabs(m[c] / n - 0.5) < 5 * sqrt(1.0 / 12 / n));
        assert_true(fabs(v[c] / n - 1.0 / 12) < 0.002);
    }
    assert_true(fabs(uv_cross / n) < 5 * (1.0 / 12) / sqrt(n)); /* the two coordinates uncorrelated */
}

/* Cosine-weighted: unit vectors on the +z side with E[z] = 2/3, E[z^2] = 1/2, E[x] = E[y] = 0. */
static void test_cosine_hemisphere_moments(void **state)
{
    (void)state;
    const int n = 200000;
    double ez = 0, ez2 = 0, ex = 0, ey = 0;
    for (int i = 0; i < n; ++i) {
        float p[2] = {mb_uniform(3, (uint64_t)i, 0, 0), mb_uniform(3, (uint64_t)i, 0, 1)}, d[3];
        mb_cosine_hemisphere(p, d);
        assert_true(d[2] >= 0);
        assert_true(fabs(d[0] * d[0] + d[1] * d[1] + d[2] * d[2] - 1) < 1e-5);
        ex += d[0], ey += d[1], ez += d[2], ez2 += d[2] * d[2];
    }
    /* sigma of z is sqrt(1/2 - 4/9) = 0.236; of z^2 sqrt(1/3 - 1/4) = 0.289 */
    assert_true(fabs(ez / n - 2.0 / 3) < 5 * 0.236 / sqrt(n));
    assert_true(fabs(ez2 / n - 0.5) < 5 * 0.289 / sqrt(n));
    assert_true(fabs(ex / n) < 5 * 0.5 / sqrt(n) && fabs(ey / n) < 5 * 0.5 / sqrt(n));
    float centre[2] = {0.5f, 0.5f}, d[3];
    mb_cosine_hemisphere(centre, d);
    assert_true(d[0] == 0 && d[1] == 0 && d[2] == 1);
    /* The polynomial sine and cosine agree with the concentric map in double precision (libm),
     * over the whole square, to float rounding. */
    double worst = 0;
    for (int i = 0; i <= 512; ++i)
        for (int j = 0; j <= 512; ++j) {
            float q[2] = {i / 512.0f * 0.99999994f, j / 512.0f * 0.99999994f}, e[3];
            mb_cosine_hemisphere(q, e);
            double a = 2.0 * q[0] - 1, b = 2.0 * q[1] - 1, r = 0, phi = 0;
            if (fabs(a) > fabs(b))
                r = a, phi = 0.78539816339744830962 * (b / a);
            else if (b != 0)
                r = b, phi = 1.57079632679489661923 - 0.78539816339744830962 * (a / b);
            const double x = r * cos(phi), y = r * sin(phi);
            worst = fmax(worst, fmax(fabs(e[0] - x), fabs(e[1] - y)));
        }
    assert_true(worst < 4e-7);
}

/* mb_sampler_points gives every kind's points bit for bit as point() does, from any first
 * index (the AO trace takes a run's points in batches of 64). */
static void test_points_batch_equals_point(void **state)
{
    (void)state;
    const mb_sampler_kind kinds[] = {MB_SAMPLER_RANDOM, MB_SAMPLER_STRATIFIED, MB_SAMPLER_SOBOL};
    for (size_t k = 0; k < sizeof kinds / sizeof kinds[0]; ++k) {
        mb_sampler s;
        mb_sampler_init(&s, kinds[k], 77);
        for (uint64_t texel = 0; texel < 40; texel += 13)
            for (uint32_t first = 0; first < 300; first += 97) {
                float batch[100][2];
                mb_sampler_points(&s, texel, first, 100, 512, batch);
                for (uint32_t i = 0; i < 100; ++i) {
                    float one[2];
                    s.point(&s, texel, first + i, 512, one);
                    assert_true(memcmp(one, batch[i], sizeof one) == 0);
                }
            }
    }
}

/* mb_ao_directions (eight lanes with AVX2 where the CPU has it) gives mb_ao_direction's bits for every point, on a
 * tilted shading normal whose lobe partly falls below the triangle (the reflected lanes), at
 * the square's centre and edges, for batch lengths that leave a scalar tail. */
static void test_directions_batch_equals_scalar(void **state)
{
    (void)state;
    mb_surface_hit hit = {0};
    const float ns[3] = {0.6f, 0.0f, 0.8f}, ng[3] = {0.0f, 0.0f, 1.0f};
    memcpy(hit.shading_normal, ns, sizeof ns);
    memcpy(hit.geometric_normal, ng, sizeof ng);
    float t[3], b[3];
    mb_orthonormal_basis(ns, t, b);
    float uv[103][2], batch[103][3];
    int reflected = 0;
    for (int round = 0; round < 50; ++round) {
        for (int i = 0; i < 103; ++i) {
            uv[i][0] = mb_uniform(5, (uint64_t)round, (uint32_t)i, 0);
            uv[i][1] = mb_uniform(5, (uint64_t)round, (uint32_t)i, 1);
        }
        uv[0][0] = uv[0][1] = 0.5f;                 /* the centre: r = 0 */
        uv[1][0] = 0.0f, uv[1][1] = 0.5f;           /* an edge: |a| = 1, b = 0 */
        uv[2][0] = uv[2][1] = 0.25f;                /* the diagonal: |a| = |b| */
        const uint32_t n = 100 + (uint32_t)(round % 4);
        mb_ao_directions(&hit, t, b, (const float(*)[2])uv, n, batch);
        for (uint32_t i = 0; i < n; ++i) {
            float one[3];
            mb_ao_direction(&hit, t, b, uv[i], one);
            assert_true(memcmp(one, batch[i], sizeof one) == 0);
            float l[3];
            mb_cosine_hemisphere(uv[i], l);
            reflected += l[0] * t[2] + l[1] * b[2] + l[2] * ns[2] < 0;
        }
    }
    assert_true(reflected > 100); /* the reflected lanes were exercised */
}

/* mb_sobol_2d's second dimension is the XOR of the direction numbers v_(k+1) = v_k ^ (v_k >> 1),
 * v_1 = 2^31, over the index's set bits: every index below 2^17 and a spread of larger ones. */
static void test_sobol_dimension_one(void **state)
{
    (void)state;
    for (uint64_t n = 0; n < (1u << 17) + 4096; ++n) {
        const uint32_t index = n < (1u << 17) ? (uint32_t)n : (uint32_t)mb_hash4(9, n, 0, 0);
        uint32_t y = 0, v = 0x80000000u;
        for (uint32_t i = index; i; i >>= 1, v ^= v >> 1)
            if (i & 1)
                y ^= v;
        uint32_t p[2];
        mb_sobol_2d(index, p);
        assert_int_equal(p[1], y);
    }
}

static void test_orthonormal_basis(void **state)
{
    (void)state;
    const float normals[][3] = {{0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {0, -1, 0}, {0.6f, 0.0f, -0.8f},
                                {0.48f, 0.6f, 0.64f}};
    for (size_t k = 0; k < sizeof normals / sizeof normals[0]; ++k) {
        const float *n = normals[k];
        float t[3], b[3];
        mb_orthonormal_basis(n, t, b);
        float tn = t[0] * n[0] + t[1] * n[1] + t[2] * n[2], bn = b[0] * n[0] + b[1] * n[1] + b[2] * n[2];
        float tb = t[0] * b[0] + t[1] * b[1] + t[2] * b[2];
        float tt = t[0] * t[0] + t[1] * t[1] + t[2] * t[2], bb = b[0] * b[0] + b[1] * b[1] + b[2] * b[2];
        assert_true(fabsf(tn) < 1e-6f && fabsf(bn) < 1e-6f && fabsf(tb) < 1e-6f);
        assert_true(fabsf(tt - 1) < 1e-6f && fabsf(bb - 1) < 1e-6f);
    }
}

/* The ray origin offset moves to the normal's side by 2^-15 of the triangle's extent, whatever
 * the extent and wherever p lies on the triangle (near the origin too: no absolute step). */
static void test_offset_scales(void **state)
{
    (void)state;
    const float n[3] = {0, 1, 0};
    const float extents[] = {1e-30f, 1e-6f, 1e-3f, 0.5f};
    const float where[] = {1.0f, 0.5f, 1e-4f, 0.0f}; /* |p| as a fraction of the extent */
    for (size_t k = 0; k < sizeof extents / sizeof extents[0]; ++k)
        for (size_t w = 0; w < sizeof where / sizeof where[0]; ++w) {
            float e = extents[k], a = where[w] * e;
            float p[3] = {a, -a, 0.5f * a}, o[3];
            mb_offset_ray_origin(p, n, e, o);
            assert_true(o[0] == p[0] && o[2] == p[2]);
            double step = (double)o[1] - (double)p[1], want = (double)e / 32768.0;
            if (!(step > 0.99 * want && step < 1.01 * want))
                fail_msg("extent %g, |p| %g: step %g, want %g", (double)e, (double)a, step, want);
        }
}

/* Directions below the geometric surface are reflected to its side. */
static void test_direction_reflected_above_geometry(void **state)
{
    (void)state;
    mb_surface_hit hit;
    memset(&hit, 0, sizeof hit);
    const float s = 0.70710678f;
    hit.shading_normal[0] = s, hit.shading_normal[1] = s; /* tilted 45 degrees from ng = +y */
    hit.geometric_normal[1] = 1;
    float t[3], b[3];
    mb_orthonormal_basis(hit.shading_normal, t, b);
    for (int i = 0; i < 10000; ++i) {
        float p[2] = {mb_uniform(9, (uint64_t)i, 0, 0), mb_uniform(9, (uint64_t)i, 0, 1)}, d[3];
        mb_ao_direction(&hit, t, b, p, d);
        assert_true(d[1] >= 0);
        assert_true(fabsf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2] - 1) < 1e-4f);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hash_keys),
        cmocka_unit_test(test_uniform_and_points),
        cmocka_unit_test(test_cosine_hemisphere_moments),
        cmocka_unit_test(test_points_batch_equals_point),
        cmocka_unit_test(test_directions_batch_equals_scalar),
        cmocka_unit_test(test_sobol_dimension_one),
        cmocka_unit_test(test_orthonormal_basis),
        cmocka_unit_test(test_offset_scales),
        cmocka_unit_test(test_direction_reflected_above_geometry),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
