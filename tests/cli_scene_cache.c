/* cli_scene_cache.c - the batch's shared high polys and scenes (cli/scene_cache.h) and the
 * library side they rest on (mb_high_scene, mb_bake_options.scene and .cancel): one load and
 * one build per file and floor, also for threads asking at once; meshes shared between the
 * floors; the slot and byte bounds evict the least recently used idle entry and never one in
 * use; an edited file is a new entry; a bake on a shared scene gives the bits of a bake that
 * builds its own; a scene of another floor or mesh is refused; a cancelled bake stops. */
#define _XOPEN_SOURCE 700
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "cli/scene_cache.h"
#include "fixtures/fixtures.h"
#include "maskbake.h"
#include "test_util.h"

#include <fcntl.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

static mb_mesh low, high;
static char path_a[1024], path_b[1024], path_c[1024];

static int setup(void **state)
{
    (void)state;
    if (!mb_test_scratch_dir("cli_scene_cache"))
        return -1;
    mb_error err = {{0}};
    mb_test_check(mb_fixture_well(0.5, 1.0, 48, &low, &high, &err), &err);
    snprintf(path_a, sizeof path_a, "%s", mb_test_path("a.ply"));
    snprintf(path_b, sizeof path_b, "%s", mb_test_path("b.ply"));
    snprintf(path_c, sizeof path_c, "%s", mb_test_path("c.obj"));
    mb_test_check(mb_mesh_save(path_a, &high, &err), &err);
    mb_test_check(mb_mesh_save(path_b, &high, &err), &err);
    mb_test_check(mb_mesh_save(path_c, &high, &err), &err);
    return 0;
}

static int teardown(void **state)
{
    mb_mesh_free(&low);
    mb_mesh_free(&high);
    return mb_test_scratch_teardown(state);
}

static mb_bake_options with_floor(int floor)
{
    mb_bake_options o = mb_test_bake_options(32, 8);
    o.floor = floor;
    return o;
}

static void one_load_and_build_per_file_and_floor(void **state)
{
    (void)state;
    scene_cache c;
    scene_cache_init(&c, 4, (size_t)1 << 30);
    mb_bake_options o0 = with_floor(0), o1 = with_floor(1);
    scene_cache_entry *a = scene_cache_acquire(&c, path_a, &o0);
    scene_cache_entry *again = scene_cache_acquire(&c, path_a, &o0);
    assert_non_null(a);
    assert_ptr_equal(a, again);
    scene_cache_entry *floored = scene_cache_acquire(&c, path_a, &o1);
    assert_non_null(floored);
    assert_ptr_not_equal(floored, a);
    /* the floor is a new scene of the same mesh */
    assert_ptr_equal(scene_cache_mesh(floored), scene_cache_mesh(a));
    assert_int_equal(c.loads, 1);
    assert_int_equal(c.builds, 2);
    assert_int_equal(c.uses, 3);
    assert_true(mb_high_scene_bytes(scene_cache_scene(a)) > 0);
    scene_cache_release(&c, a);
    scene_cache_release(&c, again);
    scene_cache_release(&c, floored);
    assert_int_equal(c.entry_count, 2); /* idle, within the bounds: kept */
    assert_null(scene_cache_acquire(&c, mb_test_path("missing.ply"), &o0));
    scene_cache_free(&c);
}

static void bounds_evict_the_least_recently_used_idle_entry(void **state)
{
    (void)state;
    scene_cache c;
    scene_cache_init(&c, 2, (size_t)1 << 30);
    mb_bake_options o = with_floor(0);
    scene_cache_entry *a = scene_cache_acquire(&c, path_a, &o), *b = scene_cache_acquire(&c, path_b, &o);
    scene_cache_release(&c, a);
    scene_cache_release(&c, b); /* a is now the least recently used */
    scene_cache_entry *e = scene_cache_acquire(&c, path_c, &o);
    assert_non_null(e);
    assert_int_equal(c.entry_count, 2);
    scene_cache_release(&c, e);
    int loads = c.loads;
    scene_cache_release(&c, scene_cache_acquire(&c, path_b, &o)); /* b stayed */
    assert_int_equal(c.loads, loads);
    scene_cache_release(&c, scene_cache_acquire(&c, path_a, &o)); /* a went */
    assert_int_equal(c.loads, loads + 1);

    /* Entries in use are never freed, whatever the bounds say; once idle they shrink to them. */
    scene_cache_entry *held[3] = {scene_cache_acquire(&c, path_a, &o), scene_cache_acquire(&c, path_b, &o),
                                  scene_cache_acquire(&c, path_c, &o)};
    for (int i = 0; i < 3; ++i)
        assert_non_null(held[i]);
    assert_int_equal(c.entry_count, 3);
    for (int i = 0; i < 3; ++i)
        assert_int_equal(scene_cache_mesh(held[i])->triangle_count, high.triangle_count);
    for (int i = 0; i < 3; ++i)
        scene_cache_release(&c, held[i]);
    assert_int_equal(c.entry_count, 2);
    scene_cache_free(&c);

    /* A byte bound below one entry keeps nothing idle. */
    scene_cache_init(&c, 4, 1);
    scene_cache_entry *one = scene_cache_acquire(&c, path_a, &o);
    assert_non_null(one);
    assert_int_equal(c.entry_count, 1);
    scene_cache_release(&c, one);
    assert_int_equal(c.entry_count, 0);
    scene_cache_free(&c);
}

static void an_edited_file_is_a_new_entry(void **state)
{
    (void)state;
    scene_cache c;
    scene_cache_init(&c, 4, (size_t)1 << 30);
    mb_bake_options o = with_floor(0);
    scene_cache_release(&c, scene_cache_acquire(&c, path_c, &o));
    struct timespec times[2] = {{0, UTIME_OMIT}, {12345, 0}}; /* a new mtime */
    assert_int_equal(utimensat(AT_FDCWD, path_c, times, 0), 0);
    scene_cache_release(&c, scene_cache_acquire(&c, path_c, &o));
    assert_int_equal(c.loads, 2);
    scene_cache_free(&c);
}

typedef struct racer {
    scene_cache *cache;
    scene_cache_entry *got;
} racer;

static void *acquire_a(void *arg)
{
    racer *r = arg;
    mb_bake_options o = with_floor(0);
    r->got = scene_cache_acquire(r->cache, path_a, &o);
    return NULL;
}

static void threads_asking_at_once_share_one_build(void **state)
{
    (void)state;
    scene_cache c;
    scene_cache_init(&c, 4, (size_t)1 << 30);
    racer r[4];
    pthread_t t[4];
    for (int i = 0; i < 4; ++i) {
        r[i].cache = &c;
        assert_int_equal(pthread_create(&t[i], NULL, acquire_a, &r[i]), 0);
    }
    for (int i = 0; i < 4; ++i)
        pthread_join(t[i], NULL);
    for (int i = 0; i < 4; ++i) {
        assert_non_null(r[i].got);
        assert_ptr_equal(r[i].got, r[0].got);
    }
    assert_int_equal(c.loads, 1);
    assert_int_equal(c.builds, 1);
    for (int i = 0; i < 4; ++i)
        scene_cache_release(&c, r[i].got);
    scene_cache_free(&c);
}

static void bake_results_equal(const mb_bake_result *x, const mb_bake_result *y)
{
    const size_t texels = (size_t)x->width * (size_t)x->height;
    assert_int_equal(x->width, y->width);
    for (int s = 0; s < MB_SIG_COUNT; ++s) {
        assert_true(!x->signals[s] == !y->signals[s]);
        if (x->signals[s])
            assert_memory_equal(x->signals[s], y->signals[s], texels * sizeof(float));
    }
    assert_memory_equal(x->coverage, y->coverage, texels);
    assert_memory_equal(x->miss, y->miss, texels);
    assert_int_equal(x->stats.rays_ao, y->stats.rays_ao);
}

static int cancel_now(void *user)
{
    (void)user;
    return 1;
}

static void a_shared_scene_bakes_the_bits_of_an_own_one(void **state)
{
    (void)state;
    mb_error err = {{0}};
    for (int floor = 0; floor < 2; ++floor) {
        mb_bake_options o = with_floor(floor);
        o.threads = 1; /* built with one thread, traced by bakes of one and two */
        mb_high_scene *scene = NULL;
        mb_test_check(mb_high_scene_build(&high, &o, &scene, &err), &err);
        mb_bake_result own, shared;
        o.threads = 2;
        mb_test_check(mb_bake(&low, &high, &o, &own, &err), &err);
        o.scene = scene;
        mb_test_check(mb_bake(&low, &high, &o, &shared, &err), &err);
        bake_results_equal(&own, &shared);
        assert_true(shared.stats.scene_built);
        mb_bake_result_free(&shared);
        mb_bake_result_free(&own);

        /* A scene of the other floor, or of another mesh (even with equal contents), is refused. */
        o.floor = !floor;
        assert_int_equal(mb_bake(&low, &high, &o, &shared, &err), MB_ERR_USAGE);
        o.floor = floor;
        mb_mesh copy = {0};
        mb_test_check(mb_mesh_alloc(&copy, high.vertex_count, high.triangle_count, 0, 0, 0, &err), &err);
        memcpy(copy.positions, high.positions, 3 * high.vertex_count * sizeof(double));
        memcpy(copy.indices, high.indices, 3 * high.triangle_count * sizeof(uint32_t));
        assert_int_equal(mb_bake(&low, &copy, &o, &shared, &err), MB_ERR_USAGE);
        mb_mesh_free(&copy);

        /* Cancelled: the bake stops and says so; the shared scene is still good afterwards. */
        o.cancel = cancel_now;
        assert_int_equal(mb_bake(&low, &high, &o, &shared, &err), MB_ERR_FAILED);
        assert_non_null(strstr(err.message, "cancelled"));
        o.cancel = NULL;
        mb_test_check(mb_bake(&low, &high, &o, &shared, &err), &err);
        mb_bake_result_free(&shared);
        mb_high_scene_free(scene);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(one_load_and_build_per_file_and_floor),
        cmocka_unit_test(bounds_evict_the_least_recently_used_idle_entry),
        cmocka_unit_test(an_edited_file_is_a_new_entry),
        cmocka_unit_test(threads_asking_at_once_share_one_build),
        cmocka_unit_test(a_shared_scene_bakes_the_bits_of_an_own_one),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
