/* bake_shard.c - a sharded bake's parts, merged and padded, give the unsharded bake's bits:
 * every signal plane, coverage and miss, for N = 1, 2, 3 and 7 shards, finite and infinite
 * padding; each tile runs in exactly one shard and the shards' counts sum to the whole's. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "fixtures/fixtures.h"
#include "maskbake.h"
#include "test_util.h"

#include <stdlib.h>
#include <string.h>

#define SIZE 80

static mb_mesh low, high;

static int setup(void **state)
{
    (void)state;
    mb_error err = {{0}};
    mb_test_check(mb_fixture_sculpt(8000, &low, &high, &err), &err);
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    mb_mesh_free(&low);
    mb_mesh_free(&high);
    return 0;
}

static mb_bake_options options(int padding, int threads)
{
    mb_bake_options o = mb_test_bake_options(SIZE, 8);
    o.threads = threads;
    o.tile_size = 16;
    o.padding = padding;
    o.signals_given = 1;
    /* every signal the sculpt fixture has data for; normal-variance (below supersample 4 its
     * own footprint) pads from its own validity, the others from the projection's */
    o.signals = MB_SIGNAL_BIT(MB_SIG_AO) | MB_SIGNAL_BIT(MB_SIG_NORMAL_VARIANCE) |
                MB_SIGNAL_BIT(MB_SIG_FILTERED_SMOOTHNESS) | MB_SIGNAL_BIT(MB_SIG_CURVATURE) |
                MB_SIGNAL_BIT(MB_SIG_CAVITY) |
                MB_SIGNAL_BIT(MB_SIG_NORMAL_X) | MB_SIGNAL_BIT(MB_SIG_NORMAL_Y) | MB_SIGNAL_BIT(MB_SIG_NORMAL_Z);
    return o;
}

static void check_shards(int padding, int n)
{
    mb_error err = {{0}};
    mb_bake_options o = options(padding, 2);
    mb_bake_result whole;
    mb_test_check(mb_bake(&low, &high, &o, &whole, &err), &err);
    assert_int_equal(whole.valid_count, 0);
    assert_true(whole.stats.miss_texels > 0 || whole.stats.covered_texels < (uint64_t)SIZE * SIZE);
    mb_bake_result merged;
    uint64_t covered = 0, miss = 0, rays = 0;
    int tiles = 0;
    for (int k = 1; k <= n; ++k) {
        mb_bake_options po = options(padding, k % 2 + 1); /* thread counts differ between parts */
        po.shard_index = k, po.shard_count = n;
        mb_bake_result part;
        mb_test_check(mb_bake(&low, &high, &po, &part, &err), &err);
        assert_int_equal(part.stats.tiles_total, whole.stats.tiles_total);
        tiles += part.stats.tiles_baked;
        covered += part.stats.covered_texels, miss += part.stats.miss_texels;
        rays += part.stats.rays_ao + part.stats.rays_projection;
        if (k == 1)
            mb_test_check(mb_bake_shard_init(&merged, &part, &err), &err);
        mb_test_check(mb_bake_shard_merge(&merged, &part, &err), &err);
        mb_bake_result_free(&part);
    }
    assert_int_equal(tiles, whole.stats.tiles_total);
    assert_int_equal(covered, whole.stats.covered_texels);
    assert_int_equal(miss, whole.stats.miss_texels);
    assert_int_equal(rays, whole.stats.rays_ao + whole.stats.rays_projection);
    assert_true(merged.valid_count > 0);
    mb_test_check(mb_bake_pad(&merged, NULL, NULL, &err), &err);
    const size_t texels = (size_t)SIZE * SIZE;
    assert_memory_equal(merged.coverage, whole.coverage, texels);
    assert_memory_equal(merged.miss, whole.miss, texels);
    int planes = 0;
    for (int s = 0; s < MB_SIG_COUNT; ++s) {
        assert_int_equal(!merged.signals[s], !whole.signals[s]);
        if (whole.signals[s]) {
            assert_memory_equal(merged.signals[s], whole.signals[s], texels * sizeof(float));
            ++planes;
        }
    }
    assert_true(planes > 5);
    mb_bake_result_free(&merged);
    mb_bake_result_free(&whole);
}

static void shards_match_padded(void **state)
{
    (void)state;
    const int ns[] = {1, 2, 3, 7};
    for (int i = 0; i < 4; ++i)
        check_shards(16, ns[i]);
}

static void shards_match_infinite_padding(void **state)
{
    (void)state;
    check_shards(MB_PADDING_INFINITE, 3);
}

/* A part alone is not the whole: its foreign tiles are uncovered and it is unpadded. */
static void part_holds_only_its_tiles(void **state)
{
    (void)state;
    mb_error err = {{0}};
    mb_bake_options o = options(16, 1);
    o.shard_index = 2, o.shard_count = 3;
    mb_bake_result part;
    mb_test_check(mb_bake(&low, &high, &o, &part, &err), &err);
    size_t foreign_covered = 0, own_covered = 0;
    for (int y = 0; y < SIZE; ++y)
        for (int x = 0; x < SIZE; ++x) {
            int c = part.coverage[(size_t)y * SIZE + (size_t)x];
            if (mb_bake_shard_of_texel(&part.stats, x, y) == 2)
                own_covered += (size_t)c;
            else
                foreign_covered += (size_t)c;
        }
    assert_int_equal(foreign_covered, 0);
    assert_true(own_covered > 0);
    assert_int_equal(own_covered, part.stats.covered_texels);
    assert_int_equal(part.stats.tiles_baked, 8); /* of 25 tiles (5 x 5 of 16 x 16): 1, 4, ..., 22 */
    mb_bake_result_free(&part);
    o.shard_index = 4;
    assert_int_equal(mb_bake(&low, &high, &o, &part, &err), MB_ERR_USAGE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(shards_match_padded),
        cmocka_unit_test(shards_match_infinite_padding),
        cmocka_unit_test(part_holds_only_its_tiles),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
