/* ao_expect.h - statistical checks of baked AO against exact answers, shared by the AO tests.
 *
 * A texel's estimate from N independent cosine rays has sigma = sqrt(V(1-V)/N). The checks:
 * - every valid texel within 5 sigma + AO_TEXEL_ALLOWANCE of the exact V (a map holds ~1000
 *   texels: 4 sigma would fail one of them by chance a few percent of the time);
 * - chosen focus texels within 4 sigma + AO_TEXEL_ALLOWANCE;
 * - the MEAN signed error over the map (texels are independent) within 4 sigma_mean +
 *   AO_MEAN_ALLOWANCE. sigma_mean is the noise of the mean, about sigma / sqrt(count), so the
 *   mean catches a bias 30 times smaller than the per-texel noise.
 * AO_TEXEL_ALLOWANCE = 0.003 covers a texel's geometric error: the fixtures' tessellation (the
 * well is a 128-gon: its opening's area is 4e-4 smaller than the disk's, shifting V by < 2e-4;
 * the trench's closed ends at L/2 = 50 w subtend < 1e-3) and float rounding of positions.
 * AO_MEAN_ALLOWANCE = 0.001 is the systematic error that may remain in the mean: bench_accuracy
 * measures it below 0.0007 (well), 0.0009 (trench) and 0.0005 (wall). A bias above it (an
 * offset too large for the scale, a wrong hemisphere) fails at any seed once it exceeds
 * 0.001 + 4 sigma_mean, about 0.003 at 1024 rays on 32 x 32 texels.
 * Texel centres map to floor positions exactly (supersample 1 samples the centre).
 * The seed comes from MB_TEST_SEED when set (so any seed can be tried), else 12345.
 */
#ifndef MB_TESTS_AO_EXPECT_H
#define MB_TESTS_AO_EXPECT_H

#include "maskbake.h"

#define AO_TEXEL_ALLOWANCE 0.003
#define AO_MEAN_ALLOWANCE 0.001

/* mb_bake with the given options, asserting success. */
void ao_bake(const mb_mesh *low, const mb_mesh *high, const mb_bake_options *o, mb_bake_result *res);

/* mb_test_bake_options (size x size texels, `samples` rays, no padding, 2 threads) with
 * unlimited AO distance and the test seed (MB_TEST_SEED or 12345). */
mb_bake_options ao_small_options(int size, int samples);

/* The test seed (MB_TEST_SEED or 12345). */
uint64_t ao_test_seed(void);

double ao_sigma(double v, int n);

/* The exact AO at UV (u, v). */
typedef double (*ao_exact_fn)(const void *ctx, double u, double v);

/* What compare_map measured: the mean signed error, its sigma, the worst |error| / sigma. */
typedef struct ao_map_error {
    double mean, mean_sigma, worst_z;
    int count;
} ao_map_error;

/* Checks every valid texel of res against exact, the focus texels (UV positions) and the mean,
 * as stated above; what is names the case in failure messages. Returns the measured errors. */
ao_map_error ao_compare_map(const mb_bake_result *res, int samples, ao_exact_fn exact, const void *ctx,
                            const double (*focus)[2], int focus_count, const char *what);

/* The well fixture's floor: radius r, depth h, low square of half-size s. */
typedef struct ao_well { double r, h, s; } ao_well;

/* ao_exact_fn of the well (ctx: ao_well): mb_fixture_well_ao at the floor point of (u, v). */
double ao_well_exact(const void *ctx, double u, double v);

/* Four texels of the well worth checking one by one: centre, mid-radius, edges, corner. */
extern const double ao_well_focus[4][2];

#endif
