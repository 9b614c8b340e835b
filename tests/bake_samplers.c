/* bake_samplers.c - the stratified and Owen-scrambled Sobol samplers: exact stratification
 * properties, per-texel decorrelation, determinism, and AO on the analytic well with the
 * samplers' own (smaller than binomial) error.
 *
 * Statistical bounds: a per-texel estimate from N binomial rays has sigma sqrt(V(1-V)/N); the
 * stratified samplers' errors are smaller, but neither normal nor known in closed form, so the
 * bake tests bound the MAP's mean square error (an average over ~4000 independent texels, whose
 * own standard error is measured from the same texels) and keep 5 of those standard errors
 * between the measurement and the bound.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "bake/sampler.h"
#include "fixtures/fixtures.h"
#include "maskbake.h"
#include "test_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const mb_sampler_kind all_kinds[] = {MB_SAMPLER_RANDOM, MB_SAMPLER_STRATIFIED, MB_SAMPLER_SOBOL};

/* Exactly one point of pts (n = 2^k, 32-bit fixed point) in each elementary interval
 * [a/2^j, (a+1)/2^j) x [c/2^(k-j), (c+1)/2^(k-j)) for every j in 0..k. */
static int is_02_net(const uint32_t (*pts)[2], uint32_t k, char *why, size_t why_size)
{
    const uint32_t n = 1u << k;
    uint8_t *seen = malloc(n);
    assert_non_null(seen);
    for (uint32_t j = 0; j <= k; ++j) {
        memset(seen, 0, n);
        for (uint32_t i = 0; i < n; ++i) {
            uint32_t a = j ? pts[i][0] >> (32 - j) : 0, c = (k - j) ? pts[i][1] >> (32 - (k - j)) : 0;
            uint32_t cell = (a << (k - j)) | c;
            if (seen[cell]++) {
                snprintf(why, why_size, "k %u: interval split %u/%u holds two points (the second is %u)", k, j,
                         k - j, i);
                free(seen);
                return 0;
            }
        }
    }
    free(seen);
    return 1;
}

/* The 2-D points of samples first..first+n-1 of a texel as 32-bit fixed point. The sampler gives
 * 24-bit floats, exact in fixed point, so elementary intervals down to 2^-24 are resolved. */
static void fixed_points(const mb_sampler *s, uint64_t texel, uint32_t first, uint32_t n, uint32_t total,
                         uint32_t (*out)[2])
{
    for (uint32_t i = 0; i < n; ++i) {
        float p[2];
        s->point(s, texel, first + i, total, p);
        for (int c = 0; c < 2; ++c) {
            assert_true(p[c] >= 0.0f && p[c] < 1.0f);
            out[i][c] = (uint32_t)((double)p[c] * 4294967296.0);
        }
    }
}

/* The unscrambled sequence, the scrambled one in every texel, and aligned blocks inside a
 * sequence (the ranges supersampled sub-positions take) are (0,k,2)-nets; point 0 is used. */
static void test_sobol_elementary_intervals(void **state)
{
    (void)state;
    enum { KMAX = 12 };
    uint32_t (*pts)[2] = malloc(sizeof *pts << KMAX);
    assert_non_null(pts);
    char why[160];
    for (uint32_t k = 0; k <= KMAX; ++k) {
        for (uint32_t i = 0; i < (1u << k); ++i)
            mb_sobol_2d(i, pts[i]);
        if (!is_02_net((const uint32_t(*)[2])pts, k, why, sizeof why))
            fail_msg("unscrambled: %s", why);
    }
    assert_int_equal(pts[0][0], 0); /* the sequence starts at the origin... */
    mb_sampler s;
    mb_sampler_init(&s, MB_SAMPLER_SOBOL, 77);
    float p0[2];
    s.point(&s, 5, 0, 16, p0);
    assert_true(p0[0] != 0.0f || p0[1] != 0.0f); /* ...which the scramble moves */
    for (uint64_t texel = 0; texel < 40; ++texel)
        for (uint32_t k = 0; k <= 10; ++k) {
            fixed_points(&s, texel * 7919, 0, 1u << k, 1u << k, pts);
            if (!is_02_net((const uint32_t(*)[2])pts, k, why, sizeof why))
                fail_msg("texel %llu, first 2^%u points: %s", (unsigned long long)texel, k, why);
            /* Block b of 2^k inside a sequence of 4 * 2^k (a 2 x 2 supersampled texel). */
            for (uint32_t b = 1; b < 4 && k <= 8; ++b) {
                fixed_points(&s, texel * 7919, b << k, 1u << k, 4u << k, pts);
                if (!is_02_net((const uint32_t(*)[2])pts, k, why, sizeof why))
                    fail_msg("texel %llu, block %u of 2^%u points: %s", (unsigned long long)texel, b, k, why);
            }
        }
    free(pts);
}

/* The scramble is a nested permutation: values sharing their top m bits still share them
 * afterwards, and the 2^m prefixes are permuted (no two collide). */
static void test_owen_scramble_is_nested(void **state)
{
    (void)state;
    for (uint32_t seed = 1; seed < 200; seed += 37) {
        for (uint32_t m = 1; m <= 8; ++m) {
            uint8_t hit[256] = {0};
            for (uint32_t prefix = 0; prefix < (1u << m); ++prefix) {
                uint32_t base = prefix << (32 - m);
                uint32_t out = mb_owen_scramble(base, seed) >> (32 - m);
                for (uint32_t low = 1; low < 50; ++low) {
                    uint32_t x = base | ((low * 0x9e3779b9u) >> m);
                    assert_int_equal(mb_owen_scramble(x, seed) >> (32 - m), out);
                }
                assert_int_equal(hit[out], 0);
                hit[out] = 1;
            }
        }
    }
}

/* The documented grid rule, and one sample per cell: every cell exactly once when the grid is
 * exact, distinct cells otherwise, each point inside its cell. */
static void test_stratified_grid_and_cells(void **state)
{
    (void)state;
    const struct { uint32_t n, columns, rows; } known[] = {
        {1, 1, 1}, {2, 2, 1}, {4, 2, 2}, {8, 4, 2}, {12, 4, 3}, {16, 4, 4}, {32, 8, 4},
        {64, 8, 8}, {128, 16, 8}, {1024, 32, 32}, {7, 3, 3}, {17, 5, 4}, {1000, 40, 25}};
    for (size_t i = 0; i < sizeof known / sizeof known[0]; ++i) {
        uint32_t c, r;
        mb_stratified_grid(known[i].n, &c, &r);
        if (c != known[i].columns || r != known[i].rows)
            fail_msg("n %u: grid %u x %u, expected %u x %u", known[i].n, c, r, known[i].columns, known[i].rows);
    }
    mb_sampler s;
    mb_sampler_init(&s, MB_SAMPLER_STRATIFIED, 3);
    uint8_t *seen = malloc(4096);
    assert_non_null(seen);
    for (uint32_t n = 1; n <= 600; ++n) {
        uint32_t c, r;
        mb_stratified_grid(n, &c, &r);
        assert_true(c * r >= n && c * r < n + 2 * c);
        assert_true(c <= 2 * r + 1 && r <= c);
        int exact = c * r == n;
        for (uint64_t texel = 0; texel < 3; ++texel) {
            memset(seen, 0, c * r);
            for (uint32_t i = 0; i < n; ++i) {
                uint32_t cell = mb_stratified_cell(3, texel, i, n);
                assert_true(cell < c * r);
                if (seen[cell]++)
                    fail_msg("n %u texel %llu: cell %u holds samples twice", n, (unsigned long long)texel, cell);
                float p[2];
                s.point(&s, texel, i, n, p);
                assert_true(p[0] >= 0 && p[0] < 1 && p[1] >= 0 && p[1] < 1);
                /* Inside the cell up to the float rounding of (cell + jitter) / columns. */
                double gx = (double)p[0] * c - cell % c, gy = (double)p[1] * r - cell / c;
                assert_true(gx > -1e-5 && gx < 1 + 1e-5 && gy > -1e-5 && gy < 1 + 1e-5);
            }
            if (exact)
                for (uint32_t k = 0; k < n; ++k)
                    assert_int_equal(seen[k], 1);
        }
    }
    free(seen);
}

/* With spare cells (n = 17 on 5 x 4) every sample's cell is uniform over the texels, so the
 * estimate is unbiased: each cell's count over T texels is binomial(T, 1/20). */
static void test_stratified_spare_cells_uniform(void **state)
{
    (void)state;
    enum { N = 17, CELLS = 20, TEXELS = 40000 };
    for (uint32_t i = 0; i < N; i += 8) {
        int count[CELLS] = {0};
        for (uint64_t t = 0; t < TEXELS; ++t)
            ++count[mb_stratified_cell(11, t, i, N)];
        const double p = 1.0 / CELLS, sd = sqrt(TEXELS * p * (1 - p));
        for (int c = 0; c < CELLS; ++c)
            if (fabs(count[c] - TEXELS * p) > 5 * sd)
                fail_msg("sample %u: cell %d chosen %d times of %d (expected %.0f +- %.0f)", i, c, count[c], TEXELS,
                         TEXELS * p, sd);
    }
}

/* An integrand on the square with a curved edge, as visibility has: a disk of radius 0.6
 * around (0.3, 0.4), clipped to the square. Its exact area is computed once numerically. */
static int in_shape(const float p[2])
{
    float dx = p[0] - 0.3f, dy = p[1] - 0.4f;
    return dx * dx + dy * dy < 0.36f;
}

static double shape_area(void)
{
    /* Midpoint rule on a 4096^2 grid: error ~ perimeter / grid^2, below 1e-6. */
    const int g = 4096;
    long inside = 0;
    for (int y = 0; y < g; ++y)
        for (int x = 0; x < g; ++x) {
            float p[2] = {(x + 0.5f) / g, (y + 0.5f) / g};
            inside += in_shape(p);
        }
    return (double)inside / ((double)g * g);
}

/* The estimate of the shape's area by texel t's n points. */
static double texel_estimate(const mb_sampler *s, uint64_t texel, uint32_t n)
{
    uint32_t in = 0;
    for (uint32_t i = 0; i < n; ++i) {
        float p[2];
        s->point(s, texel, i, n, p);
        in += (uint32_t)in_shape(p);
    }
    return (double)in / n;
}

/* Neighbouring texels (x+1 and y+1 on a 64-wide map) have uncorrelated errors: a sampler that
 * repeated one pattern over the map would have correlation 1. Also the errors have mean 0
 * (unbiased) and, for stratified and sobol, a mean square far below the binomial one. */
static void test_neighbours_decorrelated_and_unbiased(void **state)
{
    (void)state;
    enum { W = 64, H = 64, N = 64 };
    const double area = shape_area(), binomial_ms = area * (1 - area) / N;
    double *e = malloc(sizeof *e * W * H);
    assert_non_null(e);
    for (size_t k = 0; k < sizeof all_kinds / sizeof all_kinds[0]; ++k) {
        mb_sampler s;
        mb_sampler_init(&s, all_kinds[k], 2024);
        double sum = 0, sum2 = 0;
        for (uint64_t t = 0; t < W * H; ++t) {
            e[t] = texel_estimate(&s, t, N) - area;
            sum += e[t];
            sum2 += e[t] * e[t];
        }
        const double m = W * H, mean = sum / m, var = sum2 / m - mean * mean;
        assert_true(var > 0);
        /* Lag correlations over ~4000 pairs: sd 1/sqrt(pairs). */
        double cx = 0, cy = 0;
        int nx = 0, ny = 0;
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                double a = e[y * W + x] - mean;
                if (x + 1 < W)
                    cx += a * (e[y * W + x + 1] - mean), ++nx;
                if (y + 1 < H)
                    cy += a * (e[(y + 1) * W + x] - mean), ++ny;
            }
        cx /= nx * var;
        cy /= ny * var;
        const char *name = mb_sampler_name(all_kinds[k]);
        if (fabs(cx) > 5 / sqrt(nx) || fabs(cy) > 5 / sqrt(ny))
            fail_msg("%s: neighbour error correlation %.4f (x), %.4f (y) > %.4f", name, cx, cy, 5 / sqrt(nx));
        if (fabs(mean) > 5 * sqrt(var / m))
            fail_msg("%s: mean error %.5f over %d texels > 5 standard errors %.5f", name, mean, W * H,
                     5 * sqrt(var / m));
        /* The error's variance against the binomial one: random matches it within its own
         * sampling noise (the chi-square spread of a variance from 4096 values is +-2.2% at 1 sigma,
         * the 5 sigma band is 0.89..1.11); stratified and sobol are at least 3x below it (measured
         * 0.18 and 0.16 of it, each +-0.005, so the bound sits ~30 of those above). */
        double ratio = var / binomial_ms;
        if (all_kinds[k] == MB_SAMPLER_RANDOM && (ratio < 0.89 || ratio > 1.11))
            fail_msg("random: error variance %.4f of the binomial one, not 1", ratio);
        if (all_kinds[k] != MB_SAMPLER_RANDOM && ratio > 1.0 / 3)
            fail_msg("%s: error variance %.4f of the binomial one (stratification lost?)", name, ratio);
        print_message("%s: neighbour correlation %.4f / %.4f, variance ratio to binomial %.4f\n", name, cx, cy, ratio);
    }
    free(e);
}

/* Pure functions of (seed, texel, index, count): the same point whatever was asked before, for
 * every sampler; other seeds and texels give other points. */
static void test_points_are_pure(void **state)
{
    (void)state;
    for (size_t k = 0; k < sizeof all_kinds / sizeof all_kinds[0]; ++k) {
        mb_sampler a, b, c;
        mb_sampler_init(&a, all_kinds[k], 5);
        mb_sampler_init(&b, all_kinds[k], 5);
        mb_sampler_init(&c, all_kinds[k], 6);
        assert_int_equal(a.kind, all_kinds[k]);
        float first[2], again[2], other_seed[2], other_texel[2];
        a.point(&a, 123456789, 17, 64, first);
        for (uint32_t i = 0; i < 64; ++i) {
            float junk[2];
            b.point(&b, 99, 63 - i, 64, junk);
        }
        b.point(&b, 123456789, 17, 64, again);
        c.point(&c, 123456789, 17, 64, other_seed);
        a.point(&a, 123456790, 17, 64, other_texel);
        assert_memory_equal(first, again, sizeof first);
        assert_true(memcmp(first, other_seed, sizeof first) != 0);
        assert_true(memcmp(first, other_texel, sizeof first) != 0);
    }
    /* The default kind resolves to a concrete sampler; names round-trip. */
    assert_true(mb_sampler_resolve(MB_SAMPLER_DEFAULT) != MB_SAMPLER_DEFAULT);
    assert_string_equal(mb_sampler_name(MB_SAMPLER_SOBOL), "sobol");
    assert_string_equal(mb_sampler_name(MB_SAMPLER_STRATIFIED), "stratified");
    assert_null(mb_sampler_name(MB_SAMPLER_COUNT));
}

/* ------------------------------------------------------------------ bakes */

static mb_bake_options well_options(int size, int samples, mb_sampler_kind kind)
{
    mb_bake_options o = mb_test_bake_options(size, samples);
    o.ao_distance = INFINITY; /* the well's exact AO is for an unlimited distance */
    o.seed = 4321;
    o.sampler = kind;
    return o;
}

/* Every sampler gives the same bits for any thread count and tile size, with and without
 * supersampling; samplers differ from each other. */
static void test_bake_deterministic_per_sampler(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_well(1.0, 1.5, 64, &low, &high, &err), &err);
    const struct { int threads, tile; } runs[] = {{1, 64}, {2, 64}, {2, 16}, {1, 7}};
    const size_t n = 32 * 32;
    float *first_map[3] = {NULL, NULL, NULL};
    for (size_t k = 0; k < 3; ++k)
        for (int ss = 1; ss <= 2; ++ss) {
            float *ref = NULL;
            for (size_t r = 0; r < sizeof runs / sizeof runs[0]; ++r) {
                mb_bake_options o = well_options(32, 48, all_kinds[k]); /* 48: the stratified padded-grid rule */
                o.threads = runs[r].threads;
                o.tile_size = runs[r].tile;
                o.supersample = ss;
                mb_bake_result res;
                mb_test_check(mb_bake(&low, &high, &o, &res, &err), &err);
                assert_int_equal(res.stats.sampler, all_kinds[k]);
                if (!ref) {
                    ref = malloc(n * sizeof *ref);
                    assert_non_null(ref);
                    memcpy(ref, res.signals[MB_SIG_AO], n * sizeof *ref);
                } else if (memcmp(ref, res.signals[MB_SIG_AO], n * sizeof *ref) != 0) {
                    fail_msg("%s supersample %d: threads %d tile %d differs", mb_sampler_name(all_kinds[k]), ss,
                             runs[r].threads, runs[r].tile);
                }
                mb_bake_result_free(&res);
            }
            if (ss == 1)
                first_map[k] = ref;
            else
                free(ref);
        }
    assert_true(memcmp(first_map[0], first_map[1], n * sizeof(float)) != 0);
    assert_true(memcmp(first_map[1], first_map[2], n * sizeof(float)) != 0);
    for (int k = 0; k < 3; ++k)
        free(first_map[k]);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

typedef struct map_error { double ms, ms_se, bias, bias_se, binomial_ms, worst_sigma; int count; } map_error;

/* Errors of a well bake against the analytic AO at texel centres (the low square's UV map in
 * fixtures.h): mean square and its standard error, bias and its standard error, the binomial
 * mean square N rays would give, and the largest |error| in binomial sigmas. */
static map_error well_errors(const mb_bake_result *res, double r, double h, int samples)
{
    const int W = res->width, H = res->height;
    const double s = 0.7 * r;
    double *e2 = malloc(sizeof *e2 * (size_t)W * H);
    assert_non_null(e2);
    map_error m = {0, 0, 0, 0, 0, 0, 0};
    double sum = 0, sum2 = 0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            size_t i = (size_t)y * W + x;
            if (!res->coverage[i] || res->miss[i])
                continue;
            double px = ((x + 0.5) / W - 0.5) * 2 * s, pz = ((y + 0.5) / H - 0.5) * 2 * s;
            double v = mb_fixture_well_ao(r, h, hypot(px, pz)), e = res->signals[MB_SIG_AO][i] - v;
            double sigma = sqrt(v * (1 - v) / samples);
            m.worst_sigma = fmax(m.worst_sigma, fabs(e) / sigma);
            m.binomial_ms += sigma * sigma;
            sum += e;
            sum2 += e * e;
            e2[m.count++] = e * e;
        }
    assert_true(m.count > W * H / 2);
    m.ms = sum2 / m.count;
    m.bias = sum / m.count;
    m.bias_se = sqrt(fmax(0, m.ms - m.bias * m.bias) / m.count);
    double v2 = 0;
    for (int i = 0; i < m.count; ++i)
        v2 += (e2[i] - m.ms) * (e2[i] - m.ms);
    m.ms_se = sqrt(v2 / m.count / m.count);
    m.binomial_ms /= m.count;
    free(e2);
    return m;
}

/* AO on the well (r = 1, h = 1) at 64 samples, per sampler: unbiased within 5 standard errors of
 * the map's own mean (+ the fixtures' geometric allowance of 0.003, see bake_ao.c), every texel
 * within 6 binomial sigmas, and the map's mean square error below a bound that random sampling
 * cannot meet: stratified and sobol below 1/3 of the binomial mean square (measured 0.21 and
 * 0.125 of it, +-0.004), random within its binomial value (measured 1.00 +-0.02). Each bound
 * keeps 5 standard errors of the measured mean square between it and the measurement. */
static void test_well_ao_with_sampler_error(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_well(1.0, 1.0, 128, &low, &high, &err), &err);
    for (size_t k = 0; k < 3; ++k)
        for (int ss = 1; ss <= 2; ++ss) {
            mb_bake_options o = well_options(64, 64, all_kinds[k]);
            o.supersample = ss;
            mb_bake_result res;
            mb_test_check(mb_bake(&low, &high, &o, &res, &err), &err);
            map_error m = well_errors(&res, 1.0, 1.0, 64);
            const char *name = mb_sampler_name(all_kinds[k]);
            print_message("%s ss %d: rmse %.5f (binomial %.5f, ratio of mean squares %.3f +- %.3f), bias %+.5f +- "
                          "%.5f, worst %.2f sigma\n",
                          name, ss, sqrt(m.ms), sqrt(m.binomial_ms), m.ms / m.binomial_ms, m.ms_se / m.binomial_ms,
                          m.bias, m.bias_se, m.worst_sigma);
            if (fabs(m.bias) > 5 * m.bias_se + 0.003)
                fail_msg("%s ss %d: bias %+.5f > 5 x %.5f + 0.003", name, ss, m.bias, m.bias_se);
            if (m.worst_sigma > 6)
                fail_msg("%s ss %d: a texel is %.2f binomial sigmas off", name, ss, m.worst_sigma);
            double bound = all_kinds[k] == MB_SAMPLER_RANDOM ? 1.15 : 1.0 / 3;
            if (m.ms + 5 * m.ms_se > bound * m.binomial_ms)
                fail_msg("%s ss %d: mean square error %.3g (+5 se %.3g) above %.3f x binomial %.3g", name, ss, m.ms,
                         5 * m.ms_se, bound, m.binomial_ms);
            mb_bake_result_free(&res);
        }
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sobol_elementary_intervals),
        cmocka_unit_test(test_owen_scramble_is_nested),
        cmocka_unit_test(test_stratified_grid_and_cells),
        cmocka_unit_test(test_stratified_spare_cells_uniform),
        cmocka_unit_test(test_neighbours_decorrelated_and_unbiased),
        cmocka_unit_test(test_points_are_pure),
        cmocka_unit_test(test_bake_deterministic_per_sampler),
        cmocka_unit_test(test_well_ao_with_sampler_error),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
