/* bake_dilate.c - padding: ring means, reach, untouched valid texels, determinism, push-pull. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bake/dilate.h"

#define UNSET (-7.0f) /* value of invalid texels before padding: never a mean of valid ones */

/* Deterministic valid mask with a few islands and holes, and plane values on valid texels. */
static void make_image(int W, int H, uint8_t *valid, float *plane, uint32_t seed)
{
    uint32_t h = seed;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            size_t i = (size_t)y * W + x;
            double dx = x - 0.3 * W, dy = y - 0.4 * H, ex = x - 0.75 * W, ey = y - 0.7 * H;
            valid[i] = (dx * dx + dy * dy < 0.04 * W * H && (x + y) % 13 != 0) ||
                       (ex * ex + ey * ey < 0.01 * W * H) || (x == W - 1 && y == 0);
            h = h * 1664525u + 1013904223u;
            plane[i] = valid[i] ? (float)(h >> 8) / (float)(1 << 24) : UNSET;
        }
}

/* Straightforward reference: whole-image passes over a copy of the previous pass. */
static void reference_dilate(float *plane, const uint8_t *valid, int W, int H, int radius)
{
    size_t n = (size_t)W * H;
    uint8_t *v = malloc(n), *v2 = malloc(n);
    float *p2 = malloc(n * sizeof *p2);
    memcpy(v, valid, n);
    for (int pass = 0; pass < radius; ++pass) {
        memcpy(v2, v, n);
        memcpy(p2, plane, n * sizeof *p2);
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                if (v[(size_t)y * W + x])
                    continue;
                double sum = 0;
                int count = 0;
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        int nx = x + dx, ny = y + dy;
                        if (nx < 0 || ny < 0 || nx >= W || ny >= H || !v[(size_t)ny * W + nx])
                            continue;
                        sum += plane[(size_t)ny * W + nx];
                        count++;
                    }
                if (count) {
                    p2[(size_t)y * W + x] = (float)(sum / count);
                    v2[(size_t)y * W + x] = 1;
                }
            }
        memcpy(v, v2, n);
        memcpy(plane, p2, n * sizeof *p2);
    }
    free(v);
    free(v2);
    free(p2);
}

/* Chebyshev distance from texel (x, y) to the nearest valid texel (brute force). */
static int distance_to_valid(const uint8_t *valid, int W, int H, int x, int y)
{
    int best = INT32_MAX;
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i)
            if (valid[(size_t)j * W + i]) {
                int d = abs(i - x) > abs(j - y) ? abs(i - x) : abs(j - y);
                if (d < best)
                    best = d;
            }
    return best;
}

static void test_radius_one_ring_mean(void **state)
{
    (void)state;
    const int W = 9, H = 8;
    uint8_t valid[72] = {0};
    float plane[72];
    for (int i = 0; i < 72; ++i)
        plane[i] = UNSET;
    /* Two valid texels side by side plus one in a corner. */
    valid[3 * W + 3] = 1; plane[3 * W + 3] = 0.25f;
    valid[3 * W + 4] = 1; plane[3 * W + 4] = 0.75f;
    valid[0] = 1; plane[0] = 1.0f;
    mb_error err = {{0}};
    float *planes[1] = {plane};
    assert_int_equal(mb_dilate(planes, 1, valid, W, H, 1, &err), MB_OK);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            float v = plane[y * W + x];
            if (x == 0 && y == 0)
                assert_true(v == 1.0f);
            else if (x <= 1 && y <= 1)
                assert_true(v == 1.0f);
            else if (y == 3 && x == 3)
                assert_true(v == 0.25f);
            else if (y == 3 && x == 4)
                assert_true(v == 0.75f);
            else if (y >= 2 && y <= 4 && (x == 2))
                assert_true(v == 0.25f);
            else if (y >= 2 && y <= 4 && (x == 5))
                assert_true(v == 0.75f);
            else if (y >= 2 && y <= 4 && (x == 3 || x == 4))
                assert_true(v == 0.5f);
            else
                assert_true(v == UNSET);
        }
}

static void test_radius_n_reach_and_reference(void **state)
{
    (void)state;
    const int W = 61, H = 47;
    size_t n = (size_t)W * H;
    uint8_t *valid = malloc(n), *valid_copy = malloc(n);
    float *plane = malloc(n * sizeof *plane), *orig = malloc(n * sizeof *orig);
    float *ref = malloc(n * sizeof *ref);
    make_image(W, H, valid, plane, 7);
    memcpy(valid_copy, valid, n);
    memcpy(orig, plane, n * sizeof *plane);
    static const int radii[] = {1, 2, 5, 16};
    for (size_t r = 0; r < 4; ++r) {
        int radius = radii[r];
        memcpy(plane, orig, n * sizeof *plane);
        memcpy(ref, orig, n * sizeof *ref);
        mb_error err = {{0}};
        float *planes[1] = {plane};
        assert_int_equal(mb_dilate(planes, 1, valid, W, H, radius, &err), MB_OK);
        reference_dilate(ref, valid, W, H, radius);
        assert_memory_equal(valid, valid_copy, n);
        size_t filled = 0, beyond = 0;
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                size_t i = (size_t)y * W + x;
                if (valid[i]) {
                    assert_true(plane[i] == orig[i]);
                    continue;
                }
                int d = distance_to_valid(valid, W, H, x, y);
                if (d <= radius) {
                    filled++;
                    assert_true(plane[i] >= 0.0f && plane[i] <= 1.0f);
                    assert_true(fabsf(plane[i] - ref[i]) <= 1e-6f);
                } else {
                    beyond++;
                    assert_true(plane[i] == UNSET);
                }
            }
        assert_true(filled > 0);
        if (radius < 16)
            assert_true(beyond > 0);
    }
    free(valid);
    free(valid_copy);
    free(plane);
    free(orig);
    free(ref);
}

static void test_planes_independent_and_deterministic(void **state)
{
    (void)state;
    const int W = 80, H = 50;
    size_t n = (size_t)W * H;
    uint8_t *valid = malloc(n);
    float *a = malloc(n * sizeof *a), *b = malloc(n * sizeof *b), *c = malloc(n * sizeof *c);
    float *a1 = malloc(n * sizeof *a1), *b1 = malloc(n * sizeof *b1), *c2 = malloc(n * sizeof *c2);
    make_image(W, H, valid, a, 1);
    make_image(W, H, valid, b, 2);
    make_image(W, H, valid, c, 3);
    memcpy(a1, a, n * sizeof *a);
    memcpy(b1, b, n * sizeof *b);
    memcpy(c2, c, n * sizeof *c);
    mb_error err = {{0}};
    float *three[3] = {a, b, c};
    assert_int_equal(mb_dilate(three, 3, valid, W, H, 6, &err), MB_OK);
    /* Each plane alone gives the same bits as in the group; twice gives the same bits. */
    float *one_a[1] = {a1}, *one_b[1] = {b1}, *one_c[1] = {c2};
    assert_int_equal(mb_dilate(one_a, 1, valid, W, H, 6, &err), MB_OK);
    assert_int_equal(mb_dilate(one_b, 1, valid, W, H, 6, &err), MB_OK);
    assert_int_equal(mb_dilate(one_c, 1, valid, W, H, 6, &err), MB_OK);
    assert_memory_equal(a, a1, n * sizeof *a);
    assert_memory_equal(b, b1, n * sizeof *b);
    assert_memory_equal(c, c2, n * sizeof *c);
    assert_memory_not_equal(a, b, n * sizeof *a);
    free(valid);
    free(a); free(b); free(c);
    free(a1); free(b1); free(c2);
}

static void test_none_and_errors(void **state)
{
    (void)state;
    const int W = 16, H = 16;
    uint8_t valid[256];
    float plane[256], orig[256];
    make_image(W, H, valid, plane, 9);
    memcpy(orig, plane, sizeof plane);
    mb_error err = {{0}};
    float *planes[1] = {plane};
    assert_int_equal(mb_dilate(planes, 1, valid, W, H, MB_PADDING_NONE, &err), MB_OK);
    assert_memory_equal(plane, orig, sizeof plane);
    assert_int_equal(mb_dilate(planes, 1, valid, W, H, -5, &err), MB_ERR_USAGE);
    assert_true(strlen(err.message) > 0);
    assert_int_equal(mb_dilate(planes, 1, NULL, W, H, 3, &err), MB_ERR_USAGE);
    float *missing[1] = {NULL};
    assert_int_equal(mb_dilate(missing, 1, valid, W, H, 3, &err), MB_ERR_USAGE);
    /* No valid texel at all: nothing to grow from, nothing changes. */
    uint8_t none[256] = {0};
    assert_int_equal(mb_dilate(planes, 1, none, W, H, 4, &err), MB_OK);
    assert_memory_equal(plane, orig, sizeof plane);
}

static void test_infinite_fills_everything(void **state)
{
    (void)state;
    const int W = 64, H = 40;
    size_t n = (size_t)W * H;
    uint8_t *valid = malloc(n);
    float *a = malloc(n * sizeof *a), *b = malloc(n * sizeof *b);
    float *oa = malloc(n * sizeof *oa);
    make_image(W, H, valid, a, 4);
    make_image(W, H, valid, b, 5);
    memcpy(oa, a, n * sizeof *a);
    mb_error err = {{0}};
    float *planes[2] = {a, b};
    mb_result r = mb_dilate(planes, 2, valid, W, H, MB_PADDING_INFINITE, &err);
    if (r != MB_OK)
        print_error("mb_dilate(INFINITE): %s\n", err.message);
    assert_int_equal(r, MB_OK);
    for (size_t i = 0; i < n; ++i) {
        assert_true(isfinite(a[i]) && isfinite(b[i]));
        if (valid[i])
            assert_true(a[i] == oa[i]);
        else /* a mean-like fill of values in [0, 1] */
            assert_true(a[i] >= 0.0f && a[i] <= 1.0f && b[i] >= 0.0f && b[i] <= 1.0f);
    }
    free(valid);
    free(a);
    free(b);
    free(oa);
}

/* Push-pull alone: valid texels keep their bits, holes get blends inside the valid range, one
 * valid texel fills the plane with its value, and nothing valid or nothing missing changes
 * nothing. */
static void test_push_pull(void **state)
{
    (void)state;
    const int W = 61, H = 47;
    float *plane = malloc(sizeof(float) * W * H), *orig = malloc(sizeof(float) * W * H);
    uint8_t *valid = malloc((size_t)W * H);
    uint32_t s = 99;
    float vmin = 1, vmax = 0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            int i = y * W + x;
            s = s * 1664525u + 1013904223u;
            int in_big_hole = x > 10 && x < 40 && y > 5 && y < 30;
            valid[i] = !in_big_hole && (s >> 24) < 80;
            orig[i] = 0.2f + 0.6f * (float)((s >> 8) & 0xffff) / 65535.0f;
            plane[i] = valid[i] ? orig[i] : NAN; /* holes hold garbage on entry */
            if (valid[i]) {
                vmin = fminf(vmin, orig[i]);
                vmax = fmaxf(vmax, orig[i]);
            }
        }
    mb_error err = {{0}};
    float *planes[1] = {plane};
    assert_int_equal(mb_dilate(planes, 1, valid, W, H, MB_PADDING_INFINITE, &err), MB_OK);
    for (int i = 0; i < W * H; ++i) {
        if (valid[i]) {
            assert_true(plane[i] == orig[i]); /* bit-exact */
        } else {
            assert_true(isfinite(plane[i]));
            /* push-pull blends valid values: it cannot leave their range */
            assert_true(plane[i] >= vmin - 1e-5f && plane[i] <= vmax + 1e-5f);
        }
    }
    /* The big hole is filled smoothly: neighbours differ far less than the valid values do. */
    double worst = 0;
    for (int y = 12; y < 24; ++y)
        for (int x = 16; x < 34; ++x)
            worst = fmax(worst, fabs(plane[y * W + x + 1] - plane[y * W + x]));
    assert_true(worst < 0.05 * (vmax - vmin));

    /* All valid: nothing changes. None valid: nothing changes either. */
    memcpy(plane, orig, sizeof(float) * W * H);
    memset(valid, 1, (size_t)W * H);
    assert_int_equal(mb_dilate(planes, 1, valid, W, H, MB_PADDING_INFINITE, &err), MB_OK);
    assert_memory_equal(plane, orig, sizeof(float) * W * H);
    memset(valid, 0, (size_t)W * H);
    assert_int_equal(mb_dilate(planes, 1, valid, W, H, MB_PADDING_INFINITE, &err), MB_OK);
    assert_memory_equal(plane, orig, sizeof(float) * W * H);

    /* One valid texel fills the whole plane with its value. */
    valid[5 * W + 7] = 1;
    plane[5 * W + 7] = 0.625f;
    assert_int_equal(mb_dilate(planes, 1, valid, W, H, MB_PADDING_INFINITE, &err), MB_OK);
    for (int i = 0; i < W * H; ++i)
        assert_true(fabsf(plane[i] - 0.625f) < 1e-6f);
    free(plane), free(orig), free(valid);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_radius_one_ring_mean),
        cmocka_unit_test(test_radius_n_reach_and_reference),
        cmocka_unit_test(test_planes_independent_and_deterministic),
        cmocka_unit_test(test_none_and_errors),
        cmocka_unit_test(test_infinite_fills_everything),
        cmocka_unit_test(test_push_pull),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
