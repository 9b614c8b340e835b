/* pack_pack.c - the library side of `maskbake pack`: channel routing,
 * desaturation, the detail map's normal map, size checks, resizing and overwrite rules. */
#define _XOPEN_SOURCE 700
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "maskbake/pack.h"
#include "test_util.h"

/* The scratch directory goes when the group ends (tests print what they compared on failure). */
static int group_setup(void **state)
{
    (void)state;
    return mb_test_scratch_dir("pack_pack") ? 0 : -1;
}

/* Writes a float EXR whose channel c at texel i is f(i, c) (exact floats). */
static void make_image(const char *name, int w, int h, int channels, float (*f)(int, int))
{
    mb_image im = {w, h, channels, malloc(sizeof(float) * w * h * channels)};
    for (int i = 0; i < w * h; ++i)
        for (int c = 0; c < channels; ++c)
            im.pixels[i * channels + c] = f(i, c);
    mb_image_write_options wo = {MB_FORMAT_FLOAT, 1, 0, 0, 0};
    mb_error err = {{0}};
    assert_int_equal(mb_image_write(mb_test_path(name), &im, &wo, &err), MB_OK);
    free(im.pixels);
}

static float ramp(int i, int c) { return (float)((i * 3 + c * 5) % 16) / 16.0f; }
static float ramp2(int i, int c) { return (float)((i * 7 + c) % 32) / 32.0f; }
static float colour(int i, int c) { return c == 0 ? 0.8f : c == 1 ? (float)(i % 4) / 4.0f : 0.1f; }
static float gray_rgb(int i, int c) { (void)c; return (float)(i % 13) / 13.0f; }

/* A source text that outlives the call (mb_test_path's buffer does not): copied into a pool. */
static const char *src_of(const char *text)
{
    static char pool[16][1400];
    static int next;
    char *slot = pool[next++ % 16];
    snprintf(slot, sizeof pool[0], "%s", text);
    return slot;
}

static mb_pack_options *new_options(const char *layout)
{
    mb_pack_options *o = calloc(1, sizeof *o);
    assert_non_null(o);
    o->layout = layout;
    o->write.format = MB_FORMAT_FLOAT;
    o->overwrite = 1;
    return o;
}

static mb_image read_back(const char *name)
{
    mb_image im = {0};
    mb_error err = {{0}};
    assert_int_equal(mb_image_read(mb_test_path(name), &im, &err), MB_OK);
    return im;
}

/* ---------------------------------------------------------------- tests */

static void test_mask_from_images_and_constants(void **state)
{
    (void)state;
    make_image("metal.exr", 8, 6, 1, ramp);
    make_image("ao.exr", 8, 6, 1, ramp2);
    make_image("rough.exr", 8, 6, 1, gray_rgb);
    mb_pack_options *o = new_options("hdrp-mask");
    o->sources[0] = src_of(mb_test_path("metal.exr"));
    o->sources[1] = src_of(mb_test_path("ao.exr"));
    o->sources[2] = src_of("1");
    char rough[1300];
    snprintf(rough, sizeof rough, "%s:invert", mb_test_path("rough.exr"));
    o->sources[3] = src_of(rough);
    mb_pack_stats st;
    mb_error err = {{0}};
    assert_int_equal(mb_pack(mb_test_path("mask.exr"), o, &st, &err), MB_OK);
    assert_int_equal(st.width, 8);
    assert_int_equal(st.height, 6);
    assert_int_equal(st.channels, 4);
    assert_int_equal(st.images_read, 3);
    mb_image m = read_back("mask.exr");
    assert_int_equal(m.channels, 4);
    for (int i = 0; i < 48; ++i) {
        assert_true(m.pixels[4 * i + 0] == ramp(i, 0));
        assert_true(m.pixels[4 * i + 1] == ramp2(i, 0));
        assert_true(m.pixels[4 * i + 2] == 1.0f);
        assert_true(m.pixels[4 * i + 3] == 1.0f - gray_rgb(i, 0));
    }
    mb_image_free(&m);

    /* Channels not given take the specification's default 0.5. */
    memset(o->sources, 0, sizeof o->sources);
    o->sources[1] = src_of(mb_test_path("ao.exr"));
    assert_int_equal(mb_pack(mb_test_path("mask2.exr"), o, NULL, &err), MB_OK);
    m = read_back("mask2.exr");
    for (int i = 0; i < 48; ++i) {
        assert_true(m.pixels[4 * i + 0] == 0.5f);
        assert_true(m.pixels[4 * i + 1] == ramp2(i, 0));
        assert_true(m.pixels[4 * i + 2] == 0.5f);
        assert_true(m.pixels[4 * i + 3] == 0.5f);
    }
    mb_image_free(&m);
    free(o);
}

static void test_channel_select_and_desaturation(void **state)
{
    (void)state;
    make_image("colour.exr", 4, 4, 4, colour);
    make_image("grayrgb.exr", 4, 4, 3, gray_rgb);
    mb_pack_options *o = new_options("gltf-orm");
    char g[1300];
    snprintf(g, sizeof g, "%s:g", mb_test_path("colour.exr"));
    o->sources[0] = src_of(g);                         /* one channel of a colour image */
    o->sources[1] = src_of(mb_test_path("colour.exr"));     /* luminance */
    o->sources[2] = src_of(mb_test_path("grayrgb.exr"));    /* gray saved as RGB: exact */
    mb_pack_stats st;
    mb_error err = {{0}};
    assert_int_equal(mb_pack(mb_test_path("orm.exr"), o, &st, &err), MB_OK);
    assert_int_equal(st.channels, 3);
    assert_int_equal(st.images_read, 2);  /* colour.exr decoded once for two channels */
    mb_image m = read_back("orm.exr");
    assert_int_equal(m.channels, 3);
    for (int i = 0; i < 16; ++i) {
        float lum = 0.2126f * 0.8f + 0.7152f * colour(i, 1) + 0.0722f * 0.1f;
        assert_true(m.pixels[3 * i + 0] == colour(i, 1));
        assert_true(fabsf(m.pixels[3 * i + 1] - lum) < 1e-6f);
        assert_true(m.pixels[3 * i + 2] == gray_rgb(i, 0));
    }
    mb_image_free(&m);

    /* A channel the file does not have is an input error naming the file. */
    char a[1300];
    snprintf(a, sizeof a, "%s:a", mb_test_path("grayrgb.exr"));
    o->sources[2] = src_of(a);
    memset(&err, 0, sizeof err);
    assert_int_equal(mb_pack(mb_test_path("orm2.exr"), o, NULL, &err), MB_ERR_INPUT);
    assert_non_null(strstr(err.message, "grayrgb.exr"));
    /* gltf-orm has no A. */
    o->sources[2] = src_of("0");
    o->sources[3] = src_of("1");
    assert_int_equal(mb_pack(mb_test_path("orm3.exr"), o, NULL, &err), MB_ERR_USAGE);
    free(o);
}

static void test_detail_map(void **state)
{
    (void)state;
    make_image("normal.exr", 4, 2, 3, ramp);   /* X = channel 0, Y = channel 1 */
    make_image("albedo.exr", 4, 2, 3, colour);
    for (int flip = 0; flip < 2; ++flip) {
        mb_pack_options *o = new_options("hdrp-detail");
        o->normal_map = mb_test_path("normal.exr");
        o->albedo = mb_test_path("albedo.exr");
        o->normal_y_flip = flip;
        o->sources[2] = src_of("0.5");
        mb_error err = {{0}};
        assert_int_equal(mb_pack(mb_test_path("detail.exr"), o, NULL, &err), MB_OK);
        mb_image m = read_back("detail.exr");
        assert_int_equal(m.channels, 4);
        for (int i = 0; i < 8; ++i) {
            float lum = 0.2126f * 0.8f + 0.7152f * colour(i, 1) + 0.0722f * 0.1f;
            assert_true(fabsf(m.pixels[4 * i + 0] - lum) < 1e-6f);                 /* R albedo */
            assert_true(m.pixels[4 * i + 1] == (flip ? 1.0f - ramp(i, 1) : ramp(i, 1))); /* G = Y */
            assert_true(m.pixels[4 * i + 2] == 0.5f);                              /* B smoothness */
            assert_true(m.pixels[4 * i + 3] == ramp(i, 0));                        /* A = X */
        }
        mb_image_free(&m);
        free(o);
    }
    /* Conflicts and misuse are usage errors. */
    mb_error err = {{0}};
    mb_pack_options *o = new_options("hdrp-detail");
    o->normal_map = mb_test_path("normal.exr");
    o->sources[1] = src_of("0.5");
    assert_int_equal(mb_pack(mb_test_path("d2.exr"), o, NULL, &err), MB_ERR_USAGE);
    free(o);
    o = new_options("hdrp-mask");
    o->albedo = mb_test_path("albedo.exr");
    assert_int_equal(mb_pack(mb_test_path("d3.exr"), o, NULL, &err), MB_ERR_USAGE);
    free(o);
    o = new_options("hdrp-detail");
    o->normal_y_flip = 1;
    o->width = o->height = 4;
    assert_int_equal(mb_pack(mb_test_path("d4.exr"), o, NULL, &err), MB_ERR_USAGE);
    free(o);
}

static void test_sizes(void **state)
{
    (void)state;
    make_image("big.exr", 8, 6, 1, ramp);
    make_image("small.exr", 4, 3, 1, ramp2);
    mb_pack_options *o = new_options("hdrp-mask");
    o->sources[0] = src_of(mb_test_path("big.exr"));
    o->sources[1] = src_of(mb_test_path("small.exr"));
    mb_error err = {{0}};
    assert_int_equal(mb_pack(mb_test_path("sized.exr"), o, NULL, &err), MB_ERR_INPUT);
    assert_non_null(strstr(err.message, "big.exr"));
    assert_non_null(strstr(err.message, "small.exr"));
    assert_non_null(strstr(err.message, "8 x 6"));
    assert_non_null(strstr(err.message, "4 x 3"));
    struct stat st;
    assert_int_not_equal(stat(mb_test_path("sized.exr"), &st), 0);

    o->resize = 1;
    mb_pack_stats ps;
    assert_int_equal(mb_pack(mb_test_path("sized.exr"), o, &ps, &err), MB_OK);
    assert_int_equal(ps.width, 8);
    assert_int_equal(ps.height, 6);
    assert_int_equal(ps.images_resized, 1);
    mb_image m = read_back("sized.exr");
    assert_int_equal(m.width, 8);
    for (int i = 0; i < 48 * 4; ++i)
        assert_true(m.pixels[i] >= 0.0f && m.pixels[i] <= 1.0f);  /* resize ringing clamped */
    mb_image_free(&m);

    /* Every channel constant: the size must be given. */
    memset(o->sources, 0, sizeof o->sources);
    o->sources[0] = src_of("0");
    assert_int_equal(mb_pack(mb_test_path("const.exr"), o, NULL, &err), MB_ERR_USAGE);
    o->width = 3;
    o->height = 2;
    assert_int_equal(mb_pack(mb_test_path("const.exr"), o, NULL, &err), MB_OK);
    m = read_back("const.exr");
    assert_int_equal(m.width, 3);
    assert_int_equal(m.height, 2);
    for (int i = 0; i < 6; ++i) {
        assert_true(m.pixels[4 * i] == 0.0f);
        assert_true(m.pixels[4 * i + 1] == 0.5f);
    }
    mb_image_free(&m);

    /* A requested size another image does not have needs resize too. */
    o->resize = 0;
    o->sources[1] = src_of(mb_test_path("big.exr"));
    assert_int_equal(mb_pack(mb_test_path("const.exr"), o, NULL, &err), MB_ERR_INPUT);
    assert_non_null(strstr(err.message, "requested size"));
    free(o);
}

static unsigned long checksum(const char *path)
{
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    unsigned long h = 5381;
    int c;
    while ((c = fgetc(f)) != EOF)
        h = h * 33 + (unsigned long)c;
    fclose(f);
    return h;
}

static void test_output_rules(void **state)
{
    (void)state;
    make_image("in.exr", 4, 4, 1, ramp);
    unsigned long before = checksum(mb_test_path("in.exr"));
    mb_pack_options *o = new_options("hdrp-mask");
    o->sources[1] = src_of(mb_test_path("in.exr"));
    mb_error err = {{0}};
    /* The same file under another spelling is still the input, with or without overwrite. */
    char alias[1300];
    snprintf(alias, sizeof alias, "%s/./in.exr", mb_test_scratch());
    assert_int_equal(mb_pack(alias, o, NULL, &err), MB_ERR_USAGE);
    assert_non_null(strstr(err.message, "input"));
    o->overwrite = 0;
    assert_int_equal(mb_pack(mb_test_path("in.exr"), o, NULL, &err), MB_ERR_USAGE);
    assert_int_equal(checksum(mb_test_path("in.exr")), before);

    /* An existing output is replaced only with overwrite. */
    assert_int_equal(mb_pack(mb_test_path("out.exr"), o, NULL, &err), MB_OK);
    unsigned long first = checksum(mb_test_path("out.exr"));
    o->sources[0] = src_of("1");
    memset(&err, 0, sizeof err);
    assert_int_equal(mb_pack(mb_test_path("out.exr"), o, NULL, &err), MB_ERR_OUTPUT);
    assert_non_null(strstr(err.message, "out.exr"));
    assert_int_equal(checksum(mb_test_path("out.exr")), first);
    o->overwrite = 1;
    assert_int_equal(mb_pack(mb_test_path("out.exr"), o, NULL, &err), MB_OK);
    assert_int_not_equal(checksum(mb_test_path("out.exr")), first);

    /* A missing input names the file. */
    o->sources[2] = src_of(mb_test_path("absent.png"));
    memset(&err, 0, sizeof err);
    assert_int_equal(mb_pack(mb_test_path("out2.exr"), o, NULL, &err), MB_ERR_INPUT);
    assert_non_null(strstr(err.message, "absent.png"));
    o->sources[2] = src_of("0");
    o->layout = "hdrp-nope";
    assert_int_equal(mb_pack(mb_test_path("out2.exr"), o, NULL, &err), MB_ERR_USAGE);
    free(o);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mask_from_images_and_constants),
        cmocka_unit_test(test_channel_select_and_desaturation),
        cmocka_unit_test(test_detail_map),
        cmocka_unit_test(test_sizes),
        cmocka_unit_test(test_output_rules),
    };
    return cmocka_run_group_tests(tests, group_setup, mb_test_scratch_teardown);
}
