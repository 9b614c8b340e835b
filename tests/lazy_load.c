/* The OpenImageIO module's one-time load (pack/image_module.c): the first image calls, made from
 * many threads at once, all see the loaded module; an image is then read and written through it.
 * Run with $MASKBAKE_OIIO_MODULE naming a missing file (MB_EXPECT_UNLOADABLE=1), every call fails
 * with MB_ERR_FAILED naming that file, leaves its image outputs empty, and nothing crashes; a
 * later load, with the module named, succeeds (a failed load is retried, not remembered). */
#define _XOPEN_SOURCE 700
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "pack/image_oiio.h"
#include "test_util.h"

enum { kThreads = 8 };

typedef struct first_call {
    pthread_barrier_t *start;
    const char *path;
    mb_result result;
    int width, height, channels;
    mb_error err;
} first_call;

static void *info_at_once(void *arg)
{
    first_call *c = arg;
    pthread_barrier_wait(c->start);
    c->result = mb_image_info(c->path, &c->width, &c->height, &c->channels, NULL, &c->err);
    return NULL;
}

static int expect_unloadable(void)
{
    const char *v = getenv("MB_EXPECT_UNLOADABLE");
    return v && !strcmp(v, "1");
}

/* The first image calls of the process, from kThreads threads released together: each is
 * answered by the module (a missing file is MB_ERR_INPUT naming it, which only the module
 * reports), or without it each fails naming $MASKBAKE_OIIO_MODULE. Then a write and a read. */
static void concurrent_first_calls(void **state)
{
    (void)state;
    const char *missing = mb_test_path("missing.png");
    pthread_barrier_t start;
    assert_int_equal(pthread_barrier_init(&start, NULL, kThreads), 0);
    first_call calls[kThreads];
    pthread_t threads[kThreads];
    for (int i = 0; i < kThreads; ++i) {
        memset(&calls[i], 0, sizeof calls[i]);
        calls[i].start = &start;
        calls[i].path = missing;
        assert_int_equal(pthread_create(&threads[i], NULL, info_at_once, &calls[i]), 0);
    }
    for (int i = 0; i < kThreads; ++i)
        assert_int_equal(pthread_join(threads[i], NULL), 0);
    pthread_barrier_destroy(&start);
    for (int i = 0; i < kThreads; ++i) {
        assert_null(strchr(calls[i].err.message, '\n'));
        if (expect_unloadable()) {
            assert_int_equal(calls[i].result, MB_ERR_FAILED);
            assert_non_null(strstr(calls[i].err.message, getenv("MASKBAKE_OIIO_MODULE")));
        } else {
            assert_int_equal(calls[i].result, MB_ERR_INPUT);
            assert_non_null(strstr(calls[i].err.message, missing));
        }
    }
    if (expect_unloadable())
        return;
    float px[3 * 2 * 4];
    for (int i = 0; i < 24; ++i)
        px[i] = (float)i / 23.0f;
    const mb_image im = {3, 2, 4, px};
    const char *path = mb_test_path("probe.exr");
    mb_error err = {{0}};
    const mb_image_write_options wo = {MB_FORMAT_FLOAT, 0, 0, 0, 0};
    mb_test_check(mb_image_write(path, &im, &wo, &err), &err);
    mb_image back;
    mb_test_check(mb_image_read(path, &back, &err), &err);
    assert_int_equal(back.width, 3);
    assert_int_equal(back.height, 2);
    assert_int_equal(back.channels, 4);
    assert_memory_equal(back.pixels, px, sizeof px);  /* float EXR: bit-exact */
    mb_image_free(&back);
}

/* Without the module, calls that allocate an image leave it empty (so freeing it is safe), and
 * the calls that need no module still work. */
static void unloadable_outputs_empty(void **state)
{
    (void)state;
    if (!expect_unloadable())
        skip();
    mb_image im;
    memset(&im, 0x5a, sizeof im);
    mb_error err = {{0}};
    assert_int_equal(mb_image_read("anything.png", &im, &err), MB_ERR_FAILED);
    assert_null(im.pixels);
    assert_int_equal(im.width, 0);
    mb_image_free(&im);
    float px[4] = {0, 0, 0, 1};
    mb_image src = {1, 1, 4, px}, dst;
    memset(&dst, 0x5a, sizeof dst);
    assert_int_equal(mb_image_resize(&src, 2, 2, &dst, &err), MB_ERR_FAILED);
    assert_null(dst.pixels);
    assert_int_equal(mb_image_is_preview_sheet("anything.png"), 0);
    assert_int_equal(mb_image_check_format("out.png", MB_FORMAT_U16, &err), MB_OK);
    assert_int_equal(mb_image_check_format("out.tga", MB_FORMAT_U16, &err), MB_ERR_USAGE);
}

/* A failed load is not final: with the module named after the failures (as after installing it),
 * the next load succeeds and the module answers (a missing file is then MB_ERR_INPUT, which only
 * the module reports). Runs last: a loaded module stays loaded. */
static void failed_load_retried(void **state)
{
    (void)state;
    if (!expect_unloadable())
        skip();
    const char *real = getenv("MB_OIIO_MODULE_REAL");
    assert_non_null(real);
    mb_error err = {{0}};
    assert_int_equal(mb_image_module_load(&err), MB_ERR_FAILED);
    assert_non_null(strstr(err.message, getenv("MASKBAKE_OIIO_MODULE")));
    assert_int_equal(setenv("MASKBAKE_OIIO_MODULE", real, 1), 0);
    mb_test_check(mb_image_module_load(&err), &err);
    int w = 0, h = 0, c = 0;
    assert_int_equal(mb_image_info(mb_test_path("missing.png"), &w, &h, &c, NULL, &err), MB_ERR_INPUT);
}

static int group_setup(void **state)
{
    (void)state;
    return mb_test_scratch_dir(expect_unloadable() ? "lazy_unloadable" : "lazy_load") ? 0 : -1;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(concurrent_first_calls),
        cmocka_unit_test(unloadable_outputs_empty),
        cmocka_unit_test(failed_load_retried),
    };
    return cmocka_run_group_tests(tests, group_setup, mb_test_scratch_teardown);
}
