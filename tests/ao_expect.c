/* ao_expect.c - statistical checks of baked AO (contract: ao_expect.h). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "fixtures/fixtures.h"
#include "tests/ao_expect.h"
#include "tests/test_util.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void ao_bake(const mb_mesh *low, const mb_mesh *high, const mb_bake_options *o, mb_bake_result *res)
{
    mb_error err = {{0}};
    mb_test_check(mb_bake(low, high, o, res, &err), &err);
}

uint64_t ao_test_seed(void)
{
    const char *s = getenv("MB_TEST_SEED");
    return s && *s ? strtoull(s, NULL, 0) : 12345u;
}

mb_bake_options ao_small_options(int size, int samples)
{
    mb_bake_options o = mb_test_bake_options(size, samples);
    o.ao_distance = INFINITY;
    o.seed = ao_test_seed();
    return o;
}

double ao_sigma(double v, int n) { return sqrt(v * (1 - v) / n); }

ao_map_error ao_compare_map(const mb_bake_result *res, int samples, ao_exact_fn exact, const void *ctx,
                            const double (*focus)[2], int focus_count, const char *what)
{
    const int W = res->width, H = res->height;
    const float *ao = res->signals[MB_SIG_AO];
    assert_non_null(ao);
    double sum_err = 0, sum_var = 0, worst = 0;
    int count = 0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            size_t i = (size_t)y * W + x;
            if (!res->coverage[i] || res->miss[i])
                continue;
            double u = (x + 0.5) / W, v = (y + 0.5) / H;
            double e = exact(ctx, u, v);
            double d = ao[i] - e;
            double tol = 5 * ao_sigma(e, samples) + AO_TEXEL_ALLOWANCE;
            if (fabs(d) > tol)
                fail_msg("%s: texel (%d, %d): AO %.5f, exact %.5f, |error| %.5f > %.5f", what, x, y,
                         ao[i], e, fabs(d), tol);
            worst = fmax(worst, fabs(d) / (ao_sigma(e, samples) + 1e-9));
            sum_err += d;
            sum_var += e * (1 - e) / samples;
            ++count;
        }
    assert_true(count > W * H / 2);
    ao_map_error m = {sum_err / count, sqrt(sum_var) / count, worst, count};
    double mean_tol = 4 * m.mean_sigma + AO_MEAN_ALLOWANCE;
    if (fabs(m.mean) > mean_tol)
        fail_msg("%s: mean error %.6f over %d texels > %.6f (bias; sigma of the mean %.6f)", what, m.mean,
                 count, mean_tol, m.mean_sigma);
    for (int f = 0; f < focus_count; ++f) {
        int x = (int)(focus[f][0] * W), y = (int)(focus[f][1] * H);
        size_t i = (size_t)y * W + x;
        assert_true(res->coverage[i] && !res->miss[i]);
        double e = exact(ctx, (x + 0.5) / W, (y + 0.5) / H);
        double tol = 4 * ao_sigma(e, samples) + AO_TEXEL_ALLOWANCE;
        if (fabs(ao[i] - e) > tol)
            fail_msg("%s: focus texel (%d, %d): AO %.5f, exact %.5f > %.5f", what, x, y, ao[i], e, tol);
    }
    return m;
}

double ao_well_exact(const void *ctx, double u, double v)
{
    const ao_well *w = ctx;
    /* fixtures.h: u = x / (2s) + 0.5, v = z / (2s) + 0.5 on the floor square of half-size s. */
    double x = (u - 0.5) * 2 * w->s, z = (v - 0.5) * 2 * w->s;
    return mb_fixture_well_ao(w->r, w->h, sqrt(x * x + z * z));
}

const double ao_well_focus[4][2] = {{0.5, 0.5}, {0.75, 0.5}, {0.5, 0.1}, {0.9, 0.9}};
