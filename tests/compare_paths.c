/* compare_paths.c - two output folders compared through the public API alone
 * (maskbake/compare.h): pairing by name (hidden and non-image files left out), the statuses,
 * the default limit (equal), given limits, the verdict, the difference images and the refusals. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "maskbake.h"
#include "maskbake/compare.h"
#include "tests/test_util.h"

/* A 4 x 2 RGB PNG of value v everywhere except channel G of texel (1, 1), which is g11. */
static void write_png(const char *path, float v, float g11)
{
    float px[4 * 2 * 3];
    for (int i = 0; i < 4 * 2 * 3; ++i)
        px[i] = v;
    px[(1 * 4 + 1) * 3 + 1] = g11;
    mb_image im = {4, 2, 3, px};
    mb_image_write_options wo = {MB_FORMAT_U8, 1, 0, 0, 0};
    mb_error err = {{0}};
    mb_test_check(mb_image_write(path, &im, &wo, &err), &err);
}

/* A/ and B/: mask.png equal, orm.png 51/255 apart in G at (1, 1), extra.png in A only; a hidden
 * image and a text file in each, which are not compared. */
static int setup(void **state)
{
    (void)state;
    if (!mb_test_scratch_dir("compare_paths"))
        return -1;
    if (mkdir(mb_test_path("A"), 0777) || mkdir(mb_test_path("B"), 0777) || mkdir(mb_test_path("empty"), 0777) ||
        mkdir(mb_test_path("empty2"), 0777))
        return -1;
    write_png(mb_test_path("A/mask.png"), 0.2f, 0.2f);
    write_png(mb_test_path("B/mask.png"), 0.2f, 0.2f);
    write_png(mb_test_path("A/orm.png"), 0.6f, 0.6f);
    write_png(mb_test_path("B/orm.png"), 0.6f, 0.4f);
    write_png(mb_test_path("A/extra.png"), 1.0f, 1.0f);
    write_png(mb_test_path("A/.hidden.png"), 0.0f, 0.0f);
    mb_test_write_text(mb_test_path("B/notes.txt"), "not an image\n");
    return 0;
}

static const mb_compare_pair *find(const mb_compare_summary *s, const char *name)
{
    for (size_t i = 0; i < s->count; ++i)
        if (!strcmp(s->pairs[i].name, name))
            return &s->pairs[i];
    fail_msg("no pair named %s", name);
    return NULL;
}

static void test_default_is_equal(void **state)
{
    (void)state;
    char a[4096], b[4096], verdict[1024];
    snprintf(a, sizeof a, "%s", mb_test_path("A"));
    snprintf(b, sizeof b, "%s", mb_test_path("B"));
    mb_compare_summary s;
    mb_error err = {{0}};
    mb_test_check(mb_compare_paths(a, b, NULL, &s, &err), &err);
    assert_true(s.folders);
    assert_int_equal(s.count, 3); /* extra, mask, orm: sorted, no hidden file, no text */
    assert_string_equal(s.pairs[0].name, "extra.png");
    assert_string_equal(s.pairs[1].name, "mask.png");
    assert_string_equal(s.pairs[2].name, "orm.png");
    assert_int_equal(find(&s, "extra.png")->status, MB_COMPARE_MISSING_B);
    assert_int_equal(find(&s, "mask.png")->status, MB_COMPARE_PASS);
    const mb_compare_pair *orm = find(&s, "orm.png");
    assert_int_equal(orm->status, MB_COMPARE_FAIL);
    assert_int_equal(orm->channels, 3);
    assert_true(orm->channel_pass[0] && !orm->channel_pass[1] && orm->channel_pass[2]);
    assert_true(orm->diff[1].max_abs > 50.5 / 255 && orm->diff[1].max_abs < 51.5 / 255);
    assert_int_equal(orm->diff[1].max_x, 1);
    assert_int_equal(orm->diff[1].max_y, 1);
    assert_true(s.limits.has_max_abs && s.limits.max_abs == 0); /* no limit given: equal */
    assert_int_equal(s.tally[MB_COMPARE_PASS], 1);
    assert_int_equal(s.tally[MB_COMPARE_FAIL], 1);
    assert_int_equal(s.tally[MB_COMPARE_MISSING_B], 1);
    size_t wp;
    int wc;
    mb_compare_worst(&s, &wp, &wc);
    assert_string_equal(s.pairs[wp].name, "orm.png");
    assert_int_equal(wc, 1);
    mb_compare_verdict(&s, verdict, sizeof verdict);
    char expect[4200];
    snprintf(expect, sizeof expect, "extra.png: only in %s/extra.png (+1 more file failed)", a);
    assert_string_equal(verdict, expect);
    assert_string_equal(mb_compare_status_name(MB_COMPARE_MISSING_B), "missing_in_b");
    mb_compare_summary_free(&s);
    assert_null(s.pairs);
}

static void test_limits_and_diff(void **state)
{
    (void)state;
    char a[4096], b[4096], verdict[1024], over[160];
    snprintf(a, sizeof a, "%s", mb_test_path("A"));
    snprintf(b, sizeof b, "%s", mb_test_path("B"));
    mb_compare_options opts = {0};
    opts.limits.max_abs = 0.1; /* 51/255 = 0.2 is over it */
    opts.limits.has_max_abs = 1;
    opts.limits.max_bias = 0.1; /* the mean shift, 0.2 / 8, is within it */
    opts.limits.has_max_bias = 1;
    char diff_dir[4096];
    snprintf(diff_dir, sizeof diff_dir, "%s", mb_test_path("diffs"));
    opts.diff_dir = diff_dir;
    mb_compare_summary s;
    mb_error err = {{0}};
    mb_test_check(mb_compare_paths(a, b, &opts, &s, &err), &err);
    assert_int_equal(s.diff_result, MB_OK);
    const mb_compare_pair *orm = find(&s, "orm.png");
    assert_int_equal(orm->status, MB_COMPARE_FAIL);
    mb_compare_over_limits(&orm->diff[1], &s.limits, over, sizeof over);
    assert_string_equal(over, "over --max-abs 0.1");
    char path[4200];
    snprintf(path, sizeof path, "%s/orm.png.diff.png", diff_dir);
    assert_string_equal(orm->diff_path, path);
    int w, h, c;
    mb_test_check(mb_image_info(path, &w, &h, &c, NULL, &err), &err);
    assert_int_equal(w, 4 * 3); /* one panel per channel, side by side */
    assert_int_equal(h, 2);
    mb_image d = {0};
    mb_test_check(mb_image_read(path, &d, &err), &err);
    assert_int_equal(d.channels, 1);
    assert_true(d.pixels[1 * d.width + 4 + 1] > 0.99f); /* G's panel: the largest difference at gain 1/max */
    assert_true(d.pixels[1 * d.width + 1] < 0.01f);     /* R's panel: no difference */
    mb_image_free(&d);
    mb_compare_summary_free(&s);

    /* Limits loose enough: every pair that is on both sides passes; the missing one still fails. */
    opts.limits.max_abs = 0.5;
    opts.diff_dir = NULL;
    mb_test_check(mb_compare_paths(a, b, &opts, &s, &err), &err);
    assert_int_equal(find(&s, "orm.png")->status, MB_COMPARE_PASS);
    assert_int_equal(s.tally[MB_COMPARE_PASS], 2);
    mb_compare_summary_free(&s);

    /* Two images: the verdict names the worst channel and its figures. */
    char ia[4200], ib[4200];
    snprintf(ia, sizeof ia, "%s/orm.png", a);
    snprintf(ib, sizeof ib, "%s/orm.png", b);
    mb_test_check(mb_compare_paths(ia, ib, NULL, &s, &err), &err);
    assert_false(s.folders);
    assert_int_equal(s.count, 1);
    mb_compare_verdict(&s, verdict, sizeof verdict);
    assert_non_null(strstr(verdict, " vs "));
    assert_non_null(strstr(verdict, " G: rmse "));
    assert_non_null(strstr(verdict, "at (1, 1)"));
    assert_non_null(strstr(verdict, ": over --max-abs 0"));
    mb_compare_summary_free(&s);
}

static void test_refusals(void **state)
{
    (void)state;
    char a[4096], b[4096], img[4200];
    snprintf(a, sizeof a, "%s", mb_test_path("A"));
    snprintf(b, sizeof b, "%s", mb_test_path("B"));
    snprintf(img, sizeof img, "%s/mask.png", b);
    mb_compare_summary s;
    mb_error err = {{0}};
    /* A folder against an image. */
    assert_int_equal(mb_compare_paths(a, img, NULL, &s, &err), MB_ERR_USAGE);
    assert_true(s.mismatched_kinds);
    assert_non_null(strstr(err.message, "is a folder but"));
    mb_compare_summary_free(&s);
    /* The difference images inside a compared folder. */
    mb_compare_options opts = {0};
    opts.diff_dir = a;
    assert_int_equal(mb_compare_paths(a, b, &opts, &s, &err), MB_ERR_USAGE);
    assert_false(s.mismatched_kinds);
    assert_non_null(strstr(err.message, "would write into a compared folder"));
    mb_compare_summary_free(&s);
    /* A path that does not exist, and two folders without an image. */
    char missing[4200];
    snprintf(missing, sizeof missing, "%s/none", a);
    assert_int_equal(mb_compare_paths(missing, b, NULL, &s, &err), MB_ERR_INPUT);
    assert_non_null(strstr(err.message, missing));
    mb_compare_summary_free(&s);
    char e1[4096], e2[4096];
    snprintf(e1, sizeof e1, "%s", mb_test_path("empty"));
    snprintf(e2, sizeof e2, "%s", mb_test_path("empty2"));
    assert_int_equal(mb_compare_paths(e1, e2, NULL, &s, &err), MB_ERR_INPUT);
    assert_non_null(strstr(err.message, "no image files in either folder"));
    mb_compare_summary_free(&s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_default_is_equal),
        cmocka_unit_test(test_limits_and_diff),
        cmocka_unit_test(test_refusals),
    };
    return cmocka_run_group_tests(tests, setup, mb_test_scratch_teardown);
}
