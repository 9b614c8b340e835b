/* pack_layout.c - the layout table, channel neutrals, row composition and custom layouts. */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pack/layout.h"
#include "test_util.h"

static void expect_channels(const mb_layout *l, int count, const mb_channel *ch, const mb_transform *xf)
{
    assert_non_null(l);
    assert_int_equal(l->channel_count, count);
    for (int c = 0; c < count; ++c) {
        assert_int_equal(l->channels[c].source, ch[c]);
        assert_int_equal(l->channels[c].transform, xf[c]);
    }
}

static void test_builtin_table(void **state)
{
    (void)state;
    const mb_transform id4[4] = {MB_XF_IDENTITY, MB_XF_IDENTITY, MB_XF_IDENTITY, MB_XF_IDENTITY};
    /* The specification's tables. */
    expect_channels(mb_layout_find("hdrp-mask"), 4,
                    (mb_channel[]){MB_CH_METALLIC, MB_CH_AO, MB_CH_DETAIL_MASK, MB_CH_SMOOTHNESS}, id4);
    expect_channels(mb_layout_find("hdrp-detail"), 4,
                    (mb_channel[]){MB_CH_ALBEDO_DESATURATED, MB_CH_NORMAL_Y, MB_CH_DETAIL_SMOOTHNESS,
                                   MB_CH_NORMAL_X}, id4);
    /* glTF: R occlusion, G perceptual roughness = 1 - smoothness, B metallic. */
    expect_channels(mb_layout_find("gltf-orm"), 3,
                    (mb_channel[]){MB_CH_AO, MB_CH_SMOOTHNESS, MB_CH_METALLIC},
                    (mb_transform[]){MB_XF_IDENTITY, MB_XF_ONE_MINUS, MB_XF_IDENTITY});
    /* The tangent-space normal map: X, Y, Z. */
    expect_channels(mb_layout_find("normal"), 3, (mb_channel[]){MB_CH_NORMAL_X, MB_CH_NORMAL_Y, MB_CH_NORMAL_Z},
                    id4);
    assert_null(mb_layout_find("hdrp-Mask"));
    assert_null(mb_layout_find(""));
    assert_null(mb_layout_find(NULL));

    const mb_layout *const *list = mb_layout_list();
    int n = 0;
    for (; list[n]; ++n)
        assert_ptr_equal(mb_layout_find(list[n]->name), list[n]);
    assert_int_equal(n, 4);
}

static void test_channel_names_and_neutrals(void **state)
{
    (void)state;
    for (int c = 0; c < MB_CH_COUNT; ++c) {
        const char *name = mb_channel_name((mb_channel)c);
        assert_string_not_equal(name, "unknown");
        assert_int_equal(mb_channel_from_name(name), c);
        for (int d = 0; d < c; ++d)
            assert_string_not_equal(name, mb_channel_name((mb_channel)d));
    }
    assert_string_equal(mb_channel_name(MB_CH_AO), "ao");
    assert_string_equal(mb_channel_name(MB_CH_COUNT), "unknown");
    assert_int_equal(mb_channel_from_name("nope"), MB_CH_COUNT);

    mb_channel_set set;
    memset(&set, 0xff, sizeof set);
    mb_channel_set_init(&set, 8, 4);
    assert_int_equal(set.width, 8);
    assert_int_equal(set.height, 4);
    for (int c = 0; c < MB_CH_COUNT; ++c) {
        assert_null(set.planes[c]);
        assert_true(set.constants[c] == (c == MB_CH_AO || c == MB_CH_NORMAL_Z ? 1.0f : 0.5f));
        assert_true(mb_channel_neutral((mb_channel)c) == set.constants[c]);
    }
}

static void test_compose_rows(void **state)
{
    (void)state;
    enum { W = 5, H = 3 };
    float metal[W * H], ao[W * H], smooth[W * H];
    for (int i = 0; i < W * H; ++i) {
        metal[i] = (float)i / 20.0f;
        ao[i] = 1.0f - (float)i / 40.0f;
        smooth[i] = (float)(i % 4) / 4.0f;
    }
    mb_channel_set set;
    mb_channel_set_init(&set, W, H);
    set.planes[MB_CH_METALLIC] = metal;
    set.planes[MB_CH_AO] = ao;
    set.planes[MB_CH_SMOOTHNESS] = smooth;
    set.constants[MB_CH_DETAIL_MASK] = 0.75f;

    float row[W * 4];
    const mb_layout *mask = mb_layout_find("hdrp-mask");
    for (int y = 0; y < H; ++y) {
        mb_layout_compose_row(mask, &set, y, row);
        for (int x = 0; x < W; ++x) {
            int i = y * W + x;
            assert_true(row[4 * x + 0] == metal[i]);
            assert_true(row[4 * x + 1] == ao[i]);
            assert_true(row[4 * x + 2] == 0.75f);
            assert_true(row[4 * x + 3] == smooth[i]);
        }
    }
    const mb_layout *orm = mb_layout_find("gltf-orm");
    for (int y = 0; y < H; ++y) {
        mb_layout_compose_row(orm, &set, y, row);
        for (int x = 0; x < W; ++x) {
            int i = y * W + x;
            assert_true(row[3 * x + 0] == ao[i]);
            assert_true(row[3 * x + 1] == 1.0f - smooth[i]);  /* roughness */
            assert_true(row[3 * x + 2] == metal[i]);
        }
    }
    /* Constants go through the transform too: smoothness 0.8 is roughness 0.2. */
    set.planes[MB_CH_SMOOTHNESS] = NULL;
    set.constants[MB_CH_SMOOTHNESS] = 0.8f;
    mb_layout_compose_row(orm, &set, 1, row);
    for (int x = 0; x < W; ++x)
        assert_true(row[3 * x + 1] == 1.0f - 0.8f);

    /* An empty set is the neutral map: mask channels 0.5, AO 1. */
    mb_channel_set_init(&set, W, H);
    mb_layout_compose_row(mask, &set, 0, row);
    for (int x = 0; x < W; ++x) {
        assert_true(row[4 * x + 0] == 0.5f);
        assert_true(row[4 * x + 1] == 1.0f);
        assert_true(row[4 * x + 2] == 0.5f);
        assert_true(row[4 * x + 3] == 0.5f);
    }
}

static void test_custom_layout_parse(void **state)
{
    (void)state;
    mb_custom_layout l;
    mb_error err = {{0}};
    assert_int_equal(mb_layout_parse("ao,smoothness:invert,metallic,1", &l, &err), MB_OK);
    assert_int_equal(l.channel_count, 4);
    assert_false(l.slots[0].is_constant);
    assert_int_equal(l.slots[0].channel.source, MB_CH_AO);
    assert_int_equal(l.slots[0].channel.transform, MB_XF_IDENTITY);
    assert_int_equal(l.slots[1].channel.source, MB_CH_SMOOTHNESS);
    assert_int_equal(l.slots[1].channel.transform, MB_XF_ONE_MINUS);
    assert_int_equal(l.slots[2].channel.source, MB_CH_METALLIC);
    assert_true(l.slots[3].is_constant);
    assert_true(l.slots[3].constant == 1.0f);

    /* roughness is an alias of inverted smoothness; whitespace and case are forgiven. */
    assert_int_equal(mb_layout_parse(" AO , roughness ,metallic", &l, &err), MB_OK);
    assert_int_equal(l.channel_count, 3);
    assert_int_equal(l.slots[1].channel.source, MB_CH_SMOOTHNESS);
    assert_int_equal(l.slots[1].channel.transform, MB_XF_ONE_MINUS);
    assert_int_equal(mb_layout_parse("roughness:invert", &l, &err), MB_OK);
    assert_int_equal(l.slots[0].channel.transform, MB_XF_IDENTITY);

    /* A built-in name gives the built-in table. */
    assert_int_equal(mb_layout_parse("gltf-orm", &l, &err), MB_OK);
    assert_string_equal(l.name, "gltf-orm");
    assert_int_equal(l.channel_count, 3);
    assert_int_equal(l.slots[1].channel.transform, MB_XF_ONE_MINUS);

    static const char *bad[] = {"", "ao,,metallic", "ao,bogus", "ao,1.5", "ao,-0", "ao:flip",
                                "ao,ao,ao,ao,ao", "ao,0.5x", "ao,nan"};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; ++k) {
        memset(&err, 0, sizeof err);
        mb_result r = mb_layout_parse(bad[k], &l, &err);
        if (r != MB_ERR_USAGE)
            print_error("'%s' parsed (%d)\n", bad[k], r);
        assert_int_equal(r, MB_ERR_USAGE);
        assert_true(err.message[0] != 0);
        assert_null(strchr(err.message, '\n'));
        assert_int_equal(l.channel_count, 0);
    }
}

/* A parsed layout binds to a channel set and composes like a built-in one. */
static void test_custom_layout_compose_and_write(void **state)
{
    (void)state;
    enum { W = 4, H = 2 };
    float ao[W * H], smooth[W * H];
    for (int i = 0; i < W * H; ++i) {
        ao[i] = (float)i / 8.0f;
        smooth[i] = (float)(7 - i) / 8.0f;
    }
    mb_channel_set set;
    mb_channel_set_init(&set, W, H);
    set.planes[MB_CH_AO] = ao;
    set.planes[MB_CH_SMOOTHNESS] = smooth;
    set.constants[MB_CH_METALLIC] = 0.25f;
    mb_custom_layout l;
    mb_error err = {{0}};
    assert_int_equal(mb_layout_parse("ao,smoothness:invert,metallic,1", &l, &err), MB_OK);
    mb_slot_image slots;
    mb_custom_layout_bind(&l, &set, &slots);
    float row[W * 4];
    for (int y = 0; y < H; ++y) {
        mb_slots_compose_row(&slots, y, row);
        for (int x = 0; x < W; ++x) {
            int i = y * W + x;
            assert_true(row[4 * x + 0] == ao[i]);
            assert_true(row[4 * x + 1] == 1.0f - smooth[i]);
            assert_true(row[4 * x + 2] == 0.25f);
            assert_true(row[4 * x + 3] == 1.0f);
        }
    }

    /* Written as a 16-bit PNG and read back within a 16-bit step. */
    const char *dir = mb_test_scratch_dir("pack_layout");
    assert_non_null(dir);
    const char *path = mb_test_path("custom.png");
    mb_image_write_options wo = {MB_FORMAT_U16, 0, 0, 0, 0};
    assert_int_equal(mb_custom_layout_write(path, &l, &set, &wo, &err), MB_OK);
    mb_image back = {0};
    assert_int_equal(mb_image_read(path, &back, &err), MB_OK);
    assert_int_equal(back.channels, 4);
    for (int i = 0; i < W * H; ++i) {
        assert_true(fabsf(back.pixels[4 * i + 0] - ao[i]) < 1e-4f);
        assert_true(fabsf(back.pixels[4 * i + 1] - (1.0f - smooth[i])) < 1e-4f);
        assert_true(fabsf(back.pixels[4 * i + 2] - 0.25f) < 1e-4f);
        assert_true(back.pixels[4 * i + 3] == 1.0f);
    }
    mb_image_free(&back);

    /* mb_layout_write of the built-in ORM: three channels. */
    path = mb_test_path("orm.exr");
    wo.format = MB_FORMAT_FLOAT;
    assert_int_equal(mb_layout_write(path, mb_layout_find("gltf-orm"), &set, &wo, &err), MB_OK);
    assert_int_equal(mb_image_read(path, &back, &err), MB_OK);
    assert_int_equal(back.channels, 3);
    for (int i = 0; i < W * H; ++i) {
        assert_true(back.pixels[3 * i + 0] == ao[i]);
        assert_true(back.pixels[3 * i + 1] == 1.0f - smooth[i]);
        assert_true(back.pixels[3 * i + 2] == 0.25f);
    }
    mb_image_free(&back);
    assert_int_equal(mb_layout_write(path, NULL, &set, &wo, &err), MB_ERR_USAGE);
    mb_test_remove_tree(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_builtin_table),
        cmocka_unit_test(test_channel_names_and_neutrals),
        cmocka_unit_test(test_compose_rows),
        cmocka_unit_test(test_custom_layout_parse),
        cmocka_unit_test(test_custom_layout_compose_and_write),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
