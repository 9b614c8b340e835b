/* job_shard.c - a sharded bake through the public API alone (maskbake/shard.h, maskbake/job.h)
 * on the demo fixture: two shards' parts written by mb_shard_write_part as the job's part
 * writer, read back with the caller's strings as recorded, merged in a job to the unsharded
 * bake's mask map bit for bit (padding included); parts of another settings key, a missing shard and a changed input
 * refused with the part or file named. */
#define _GNU_SOURCE
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "maskbake/job.h"
#include "maskbake/shard.h"
#include "tests/test_util.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char low_path[1024], high_path[1024];
static mb_output mask_output;

/* The demo's low and high poly copied into the scratch folder (the test changes the high one):
 * its UV islands leave texels uncovered, so the merge's padding shows in the map. */
static int setup(void **state)
{
    (void)state;
    const char *src = getenv("MB_SOURCE_DIR");
    if (!src || !mb_test_scratch_dir("job_shard"))
        return -1;
    const char *names[2] = {"low.obj", "high.ply"};
    char *paths[2] = {low_path, high_path};
    for (int i = 0; i < 2; ++i) {
        char from[1200];
        snprintf(from, sizeof from, "%s/fixtures/demo/%s", src, names[i]);
        size_t n = 0;
        unsigned char *bytes = mb_test_read_file(from, &n);
        snprintf(paths[i], sizeof low_path, "%s", mb_test_path(names[i]));
        mb_test_write_file(paths[i], bytes, n);
        free(bytes);
    }
    mb_error err = {{0}};
    const char *file = NULL;
    mb_custom_layout layout;
    if (mb_output_builtin_init("mask", &mask_output, &err) != MB_OK || !mb_output_builtin("mask", &layout, &file)) {
        fprintf(stderr, "%s\n", err.message);
        return -1;
    }
    mask_output.name = strdup(file);
    return 0;
}

/* What the part writer records: the caller's strings and its settings key. */
typedef struct recorded {
    const char *const *args;
    int count;
    const char *key;
    const char *out;
} recorded;

static mb_result write_part(void *user, const mb_bake_result *res, const double lo[2][3], const double hi[2][3],
                            const struct json_t *identity, mb_output_set *set, mb_error *err)
{
    const recorded *r = user;
    const mb_shard_part_options po = {r->out, r->args, r->count, r->key, strlen(r->key) + 1, identity};
    return mb_shard_write_part(&po, res, lo, hi, set, err);
}

static mb_job_options job(const char *out, int shard, int shards, recorded *rec)
{
    mb_job_options o = {.low.path = low_path, .high.path = high_path, .out.path = out, .outputs = &mask_output,
                        .output_count = 1, .identity_settings = "size 48x40, samples 8"};
    o.bake = mb_test_bake_options(48, 8);
    o.bake.height = 40;
    o.bake.tile_size = 16;
    o.bake.padding = 3;
    o.bake.shard_index = shard;
    o.bake.shard_count = shards;
    o.part_writer = (mb_job_part_writer){write_part, rec};
    return o;
}

static void run(const mb_job_options *o)
{
    mb_job_result res = {0};
    mb_error err = {{0}};
    mb_test_check(mb_job_run(o, &res, &err), &err);
    mb_job_result_free(&res);
}

static void test_parts_merge_to_the_whole(void **state)
{
    (void)state;
    static const char *const args[] = {"--alpha", "two words", "--beta=1"};
    char whole[1024], parts_dir[1024], merged[1024], other[1024], path[1200], path2[1200];
    snprintf(whole, sizeof whole, "%s", mb_test_path("whole"));
    snprintf(parts_dir, sizeof parts_dir, "%s", mb_test_path("parts"));
    snprintf(merged, sizeof merged, "%s", mb_test_path("merged"));
    snprintf(other, sizeof other, "%s", mb_test_path("other"));
    recorded rec = {args, 3, "settings A", parts_dir};
    mb_job_options o = job(whole, 0, 0, &rec);
    run(&o);
    for (int k = 1; k <= 3; ++k) {
        o = job(parts_dir, k, 3, &rec);
        run(&o);
    }
    snprintf(path, sizeof path, "%s/part-2-of-3.exr", parts_dir);
    FILE *f = fopen(path, "rb");
    assert_non_null(f); /* the part, not the outputs */
    fclose(f);
    snprintf(path, sizeof path, "%s/mask.png", parts_dir);
    assert_null(fopen(path, "rb"));

    mb_shard_parts *parts = NULL;
    mb_error err = {{0}};
    const char *given[] = {parts_dir};
    mb_test_check(mb_shard_parts_open(given, 1, &parts, &err), &err);
    int count = 0;
    const char *cwd = NULL;
    const char *const *back = mb_shard_parts_args(parts, &count, &cwd);
    assert_int_equal(count, 3);
    for (int i = 0; i < 3; ++i)
        assert_string_equal(back[i], args[i]);
    assert_true(cwd[0] == '/');

    mb_job_parts stand_in;
    mb_shard_parts_job(parts, &stand_in);
    o = job(merged, 0, 0, &rec);
    o.parts = &stand_in;
    run(&o);
    snprintf(path, sizeof path, "%s/mask.png", whole);
    snprintf(path2, sizeof path2, "%s/mask.png", merged);
    size_t na = 0, nb = 0;
    unsigned char *a = mb_test_read_file(path, &na), *b = mb_test_read_file(path2, &nb);
    assert_int_equal(na, nb);
    assert_memory_equal(a, b, na); /* padding included */
    free(a);
    free(b);

    /* The planes merged alone: the unsharded bake's coverage. */
    mb_bake_result res;
    mb_test_check(mb_shard_parts_merge(parts, NULL, NULL, &res, &err), &err);
    assert_int_equal(res.width, 48);
    assert_int_equal(res.height, 40);
    assert_int_equal(res.stats.shard_count, 0);
    assert_true(res.stats.covered_texels > 0);
    mb_bake_result_free(&res);
    mb_shard_parts_free(parts);

    /* A part of another settings key does not join them. */
    recorded rec2 = {args, 3, "settings B", other};
    o = job(other, 3, 3, &rec2);
    run(&o);
    char p1[1200], p2[1200], p3[1200];
    snprintf(p1, sizeof p1, "%s/part-1-of-3.json", parts_dir);
    snprintf(p2, sizeof p2, "%s/part-2-of-3.exr", parts_dir);
    snprintf(p3, sizeof p3, "%s/part-3-of-3.json", other);
    const char *mixed[] = {p1, p2, p3};
    assert_int_equal(mb_shard_parts_open(mixed, 3, &parts, &err), MB_ERR_INPUT);
    assert_null(parts);
    assert_non_null(strstr(err.message, "baked with other options than"));
    assert_non_null(strstr(err.message, p3));
    /* A shard missing. */
    assert_int_equal(mb_shard_parts_open(mixed, 2, &parts, &err), MB_ERR_INPUT);
    assert_non_null(strstr(err.message, "shard 3 of 3 is missing among the parts given"));

    /* The high poly changed since the shards read it: the merge refuses, naming it. */
    mb_test_check(mb_shard_parts_open(given, 1, &parts, &err), &err);
    size_t n = 0;
    unsigned char *text = mb_test_read_file(high_path, &n);
    text[n - 1] ^= 1;
    mb_test_write_file(high_path, text, n);
    mb_shard_parts_job(parts, &stand_in);
    o = job(mb_test_path("merged2"), 0, 0, &rec);
    o.parts = &stand_in;
    mb_job_result jr = {0};
    assert_int_equal(mb_job_run(&o, &jr, &err), MB_ERR_INPUT);
    assert_non_null(strstr(err.message, "the inputs changed since the shards read them"));
    assert_non_null(strstr(err.message, "high.ply"));
    mb_job_result_free(&jr);
    text[n - 1] ^= 1;
    mb_test_write_file(high_path, text, n);
    free(text);
    mb_shard_parts_free(parts);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_parts_merge_to_the_whole),
    };
    const int failed = cmocka_run_group_tests(tests, setup, mb_test_scratch_teardown);
    free(mask_output.name);
    return failed;
}
