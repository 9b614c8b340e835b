/* bake_high_scene.c - a high-poly scene built once (mb_high_scene) and traced by several bakes,
 * as --per-material does: each bake gives the bits of a bake that builds its own scene, for
 * every signal that traces rays, and a scene of another mesh or floor is refused. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "fixtures/fixtures.h"
#include "maskbake.h"
#include "tests/test_util.h"

#include <stdlib.h>
#include <string.h>

/* Options tracing projection, AO (adaptive too) and the normals' own footprint, with padding. */
static mb_bake_options traced_options(int adaptive)
{
    mb_bake_options o = mb_test_bake_options(24, 16);
    o.padding = 4;
    o.signals_given = 1;
    o.signals = MB_SIGNAL_BIT(MB_SIG_AO) | MB_SIGNAL_BIT(MB_SIG_NORMAL_VARIANCE) | MB_SIGNAL_BIT(MB_SIG_NORMAL_X) |
                MB_SIGNAL_BIT(MB_SIG_NORMAL_Y) | MB_SIGNAL_BIT(MB_SIG_NORMAL_Z) | MB_SIGNAL_BIT(MB_SIG_CURVATURE);
    if (adaptive) {
        o.samples = 0;
        o.ao_error = 0.05;
    }
    return o;
}

static void assert_same_bake(const mb_bake_result *a, const mb_bake_result *b)
{
    const size_t n = (size_t)a->width * (size_t)a->height;
    assert_int_equal(a->width, b->width);
    assert_int_equal(a->height, b->height);
    assert_memory_equal(a->coverage, b->coverage, n);
    assert_memory_equal(a->miss, b->miss, n);
    for (int s = 0; s < MB_SIG_COUNT; ++s) {
        assert_int_equal(a->signals[s] != NULL, b->signals[s] != NULL);
        if (a->signals[s])
            assert_memory_equal(a->signals[s], b->signals[s], n * sizeof(float));
    }
    assert_int_equal(a->ao_rays != NULL, b->ao_rays != NULL);
    if (a->ao_rays)
        assert_memory_equal(a->ao_rays, b->ao_rays, n * sizeof(float));
    assert_int_equal(a->stats.rays_ao, b->stats.rays_ao);
    assert_int_equal(a->stats.rays_projection, b->stats.rays_projection);
    assert_int_equal(a->stats.covered_texels, b->stats.covered_texels);
}

/* The well's floor cut in two halves (by triangle index), each baked alone twice: with its own
 * scene and with the one shared scene; the second half reuses the scene the first traced. */
static void check_halves(int adaptive)
{
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_well(1.0, 1.0, 64, &low, &high, &err), &err);
    mb_bake_options o = traced_options(adaptive);
    mb_high_scene *scene = NULL;
    mb_test_check(mb_high_scene_build(&high, &o, &scene, &err), &err);
    assert_non_null(scene);
    assert_true(mb_high_scene_build_seconds(scene) >= 0);
    unsigned char *keep = malloc(low.triangle_count);
    assert_non_null(keep);
    for (int half = 0; half < 2; ++half) {
        for (size_t t = 0; t < low.triangle_count; ++t)
            keep[t] = (t < low.triangle_count / 2) == (half == 0);
        mb_mesh part = {0};
        mb_test_check(mb_mesh_select_triangles(&low, keep, &part, &err), &err);
        mb_bake_result own, shared;
        mb_test_check(mb_bake(&part, &high, &o, &own, &err), &err);
        mb_bake_options so = o;
        so.scene = scene;
        so.threads = 1; /* the scene's build threads do not decide the bits either */
        mb_test_check(mb_bake(&part, &high, &so, &shared, &err), &err);
        assert_true(own.stats.covered_texels > 0);
        assert_true(own.stats.rays_ao > 0);
        assert_same_bake(&own, &shared);
        assert_int_equal(own.stats.scene_built, 1);
        assert_int_equal(shared.stats.scene_built, 1);
        assert_true(shared.stats.seconds_scene_build == 0);
        mb_bake_result_free(&own);
        mb_bake_result_free(&shared);
        mb_mesh_free(&part);
    }
    free(keep);
    mb_high_scene_free(scene);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

static void test_shared_scene_gives_the_same_bits(void **state)
{
    (void)state;
    check_halves(0);
}

static void test_shared_scene_gives_the_same_bits_adaptive(void **state)
{
    (void)state;
    check_halves(1);
}

/* A scene of another mesh (even an identical copy) or built without the floor the bake asks
 * for, or with another BVH build, is a usage error, not a silent bake of the wrong surface. */
static void test_shared_scene_of_another_mesh_is_refused(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0}, copy = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_well(1.0, 1.0, 32, &low, &high, &err), &err);
    mb_test_check(mb_mesh_copy(&high, &copy, &err), &err);
    mb_bake_options o = traced_options(0);
    mb_high_scene *scene = NULL;
    mb_test_check(mb_high_scene_build(&high, &o, &scene, &err), &err);
    o.scene = scene;
    mb_bake_result res;
    assert_int_equal(mb_bake(&low, &copy, &o, &res, &err), MB_ERR_USAGE);
    assert_non_null(strstr(err.message, "the given scene was built from another high poly"));
    o.floor = 1;
    assert_int_equal(mb_bake(&low, &high, &o, &res, &err), MB_ERR_USAGE);
    o.floor = 0;
    o.bvh = MB_BVH_LOW; /* built MEDIUM */
    assert_int_equal(mb_bake(&low, &high, &o, &res, &err), MB_ERR_USAGE);
    assert_non_null(strstr(err.message, "BVH build"));
    o.bvh = MB_BVH_MEDIUM;
    /* Without the high poly's signals no scene is read, so a stale one does no harm. */
    o.floor = 0;
    o.signals = 0; /* coverage only */
    mb_test_check(mb_bake(&low, NULL, &o, &res, &err), &err);
    assert_int_equal(res.stats.scene_built, 0);
    mb_bake_result_free(&res);
    mb_high_scene *none = scene;
    assert_int_equal(mb_high_scene_build(NULL, NULL, &none, &err), MB_ERR_USAGE);
    assert_null(none);
    mb_high_scene_free(scene);
    mb_high_scene_free(NULL);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
    mb_mesh_free(&copy);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_shared_scene_gives_the_same_bits),
        cmocka_unit_test(test_shared_scene_gives_the_same_bits_adaptive),
        cmocka_unit_test(test_shared_scene_of_another_mesh_is_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
