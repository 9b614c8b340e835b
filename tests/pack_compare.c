/* pack_compare.c - mb_image_compare: per-channel figures against values worked out by hand,
 * the non-finite rules, the difference image and the size/channel checks. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "pack/image_oiio.h"

/* 4 x 2 texels, 2 channels: channel 0 differs by 0.1 at (1, 0) and 0.3 at (2, 1); channel 1
 * is B = A + 0.05 everywhere (a pure bias). */
static void make_pair(float a[16], float b[16])
{
    for (int i = 0; i < 8; ++i) {
        a[2 * i] = 0.1f * (float)i;
        a[2 * i + 1] = 0.5f;
        b[2 * i] = a[2 * i];
        b[2 * i + 1] = 0.55f;
    }
    b[2 * 1] += 0.1f;       /* (1, 0) */
    b[2 * (4 + 2)] -= 0.3f; /* (2, 1) */
}

static void test_figures(void **state)
{
    (void)state;
    float pa[16], pb[16];
    make_pair(pa, pb);
    mb_image a = {4, 2, 2, pa}, b = {4, 2, 2, pb}, d = {0};
    mb_image_channel_diff diff[2];
    mb_error err = {{0}};
    assert_int_equal(mb_image_compare(&a, &b, diff, &d, &err), MB_OK);
    /* Channel 0: errors 0.1 and 0.3 among 8 values. */
    assert_true(fabs(diff[0].rmse - sqrt((0.01 + 0.09) / 8)) < 1e-6);
    assert_true(fabs(diff[0].max_abs - 0.3) < 1e-6);
    assert_int_equal(diff[0].max_x, 2);
    assert_int_equal(diff[0].max_y, 1);
    assert_true(fabs(diff[0].mean_abs - 0.4 / 8) < 1e-6);
    assert_true(fabs(diff[0].bias - (0.3 - 0.1) / 8) < 1e-6); /* mean(a) - mean(b) */
    assert_true(fabs(diff[0].psnr - 20 * log10(1 / diff[0].rmse)) < 1e-9);
    /* Channel 1: a constant offset: RMSE = max = |bias| = 0.05. */
    assert_true(fabs(diff[1].rmse - 0.05) < 1e-6);
    assert_true(fabs(diff[1].max_abs - 0.05) < 1e-6);
    assert_true(fabs(diff[1].bias + 0.05) < 1e-6);
    /* The difference image is |a - b| per channel. */
    assert_int_equal(d.width, 4);
    assert_int_equal(d.channels, 2);
    for (int i = 0; i < 16; ++i)
        assert_true(fabsf(d.pixels[i] - fabsf(pa[i] - pb[i])) < 1e-7f);
    mb_image_free(&d);
}

static void test_identical(void **state)
{
    (void)state;
    float pa[16], pb[16];
    make_pair(pa, pb);
    mb_image a = {4, 2, 2, pa};
    mb_image_channel_diff diff[2];
    assert_int_equal(mb_image_compare(&a, &a, diff, NULL, NULL), MB_OK);
    for (int c = 0; c < 2; ++c) {
        assert_true(diff[c].rmse == 0 && diff[c].max_abs == 0 && diff[c].bias == 0);
        assert_true(isinf(diff[c].psnr) && diff[c].psnr > 0);
    }
}

static void test_non_finite(void **state)
{
    (void)state;
    /* One channel, 4 texels: NaN = NaN, Inf = Inf, 0 vs NaN, 1 vs 1. */
    float pa[4] = {NAN, INFINITY, 0.0f, 1.0f}, pb[4] = {NAN, INFINITY, NAN, 1.0f};
    mb_image a = {4, 1, 1, pa}, b = {4, 1, 1, pb}, d = {0};
    mb_image_channel_diff diff[1];
    assert_int_equal(mb_image_compare(&a, &b, diff, &d, NULL), MB_OK);
    assert_true(isinf(diff[0].max_abs) && isinf(diff[0].rmse));
    assert_int_equal(diff[0].max_x, 2);
    assert_true(d.pixels[0] == 0 && d.pixels[1] == 0 && isinf(d.pixels[2]) && d.pixels[3] == 0);
    mb_image_free(&d);
    /* Matching non-finite values alone count as equal. */
    pb[2] = 0.0f;
    assert_int_equal(mb_image_compare(&a, &b, diff, NULL, NULL), MB_OK);
    assert_true(diff[0].rmse == 0 && diff[0].max_abs == 0);
}

static void test_mismatch(void **state)
{
    (void)state;
    float pa[16] = {0}, pb[16] = {0};
    mb_image a = {4, 2, 2, pa}, wide = {8, 1, 2, pb}, three = {2, 2, 3, pb}, d = {0};
    mb_image_channel_diff diff[3];
    mb_error err = {{0}};
    assert_int_equal(mb_image_compare(&a, &wide, diff, &d, &err), MB_ERR_INPUT);
    assert_non_null(strstr(err.message, "sizes differ: 4 x 2 and 8 x 1"));
    assert_null(d.pixels);
    /* Same texel count, other channel count: named as such. */
    mb_image a3 = {2, 2, 2, pa};
    assert_int_equal(mb_image_compare(&a3, &three, diff, NULL, &err), MB_ERR_INPUT);
    assert_non_null(strstr(err.message, "channel counts differ: 2 and 3"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_figures),
        cmocka_unit_test(test_identical),
        cmocka_unit_test(test_non_finite),
        cmocka_unit_test(test_mismatch),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
