/* pack_preview.c - the preview sheet: its layout as data (exact rectangles and labels of a
 * 2-map bake, rows, spans, wrapping, no overlap), file roles, and the drawing of small images
 * whose sheet pixels are known (channels in place, alpha not multiplied in, a one-texel miss
 * marked after downsampling). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>

#include "pack/image_oiio.h"
#include "maskbake/preview.h"
#include "tests/test_util.h"

static mb_preview_image image_of(const char *name, int w, int h, int channels)
{
    mb_preview_image im;
    memset(&im, 0, sizeof im);
    im.name = name;
    im.role = mb_preview_role_of(name, &im.layout, &im.unit);
    im.width = w;
    im.height = h;
    im.channels = channels;
    return im;
}

static int rects_overlap(mb_preview_rect a, mb_preview_rect b)
{
    return a.x < b.x + b.width && b.x < a.x + a.width && a.y < b.y + b.height && b.y < a.y + a.height;
}

static void assert_rect(mb_preview_rect r, int x, int y, int w, int h)
{
    assert_int_equal(r.x, x);
    assert_int_equal(r.y, y);
    assert_int_equal(r.width, w);
    assert_int_equal(r.height, h);
}

/* Every label band and picture lies inside the sheet, none overlaps another, and each picture
 * sits right under its own band. */
static void assert_disjoint(const mb_preview_sheet *sh)
{
    mb_preview_rect *all = malloc((2 * (size_t)sh->tile_count + 1) * sizeof *all);
    assert_non_null(all);
    int n = 0;
    if (sh->title[0])
        all[n++] = sh->title_band;
    for (int i = 0; i < sh->tile_count; ++i) {
        const mb_preview_tile *t = &sh->tiles[i];
        assert_int_equal(t->picture.x, t->label_band.x);
        assert_int_equal(t->picture.y, t->label_band.y + t->label_band.height);
        assert_true(t->picture.width <= t->label_band.width);
        all[n++] = t->label_band;
        all[n++] = t->picture;
    }
    for (int i = 0; i < n; ++i) {
        assert_true(all[i].x >= MB_PREVIEW_MARGIN && all[i].y >= MB_PREVIEW_MARGIN);
        assert_true(all[i].x + all[i].width <= sh->width - MB_PREVIEW_MARGIN);
        assert_true(all[i].y + all[i].height <= sh->height - MB_PREVIEW_MARGIN);
        for (int j = i + 1; j < n; ++j)
            assert_false(rects_overlap(all[i], all[j]));
    }
    free(all);
}

/* The issue's case: a bake that wrote mask.png and orm.png (plus files that are not images). */
static void test_two_map_layout(void **state)
{
    (void)state;
    mb_preview_image ims[2] = {image_of("mask.png", 1024, 1024, 4), image_of("orm.png", 1024, 1024, 3)};
    mb_preview_layout_input in = {ims, 2, 0, 128, NULL};
    mb_preview_sheet sh;
    mb_error err = {{0}};
    assert_int_equal(mb_preview_layout(&in, &sh, &err), MB_OK);
    /* N = 128: labels 12 px in an 18 px band (no notes), 4 columns. */
    assert_int_equal(sh.tile, 128);
    assert_int_equal(sh.label_size, 12);
    assert_int_equal(sh.width, 8 + 4 * 128 + 3 * 8 + 8);
    assert_int_equal(sh.tile_count, 7);
    static const char *const labels[7] = {"mask.png R metallic", "mask.png G ao", "mask.png B detail_mask",
                                          "mask.png A smoothness", "orm.png R ao", "orm.png G roughness",
                                          "orm.png B metallic"};
    for (int i = 0; i < 7; ++i) {
        const mb_preview_tile *t = &sh.tiles[i];
        const int row = i < 4 ? 0 : 1, col = i < 4 ? i : i - 4;
        const int x = 8 + col * (128 + 8), y = 8 + row * (18 + 128 + 8);
        assert_string_equal(t->label, labels[i]);
        assert_string_equal(t->note, "");
        assert_int_equal(t->kind, MB_TILE_GRAY);
        assert_int_equal(t->image, row);
        assert_int_equal(t->channel, col);
        assert_rect(t->label_band, x, y, 128, 18);
        assert_rect(t->picture, x, y + 18, 128, 128);
    }
    assert_int_equal(sh.height, 8 + 2 * (18 + 128) + 8 + 8);
    assert_disjoint(&sh);
    mb_preview_sheet_free(&sh);
}

/* A --per-material bake of 19 materials: 57 maps and the coverage tile, 209 tiles, on one sheet
 * (no fixed limit). Left to the layout, the side is the default while the sheet fits; 100
 * materials (300 maps) no longer fit at 256 and are laid out at a smaller side. */
static void test_many_materials_layout(void **state)
{
    (void)state;
    enum { MANY = 300 };
    mb_preview_image *ims = calloc(MANY + 1, sizeof *ims);
    char (*names)[32] = calloc(MANY, sizeof *names);
    assert_non_null(ims);
    assert_non_null(names);
    for (int i = 0; i < MANY; ++i) {
        snprintf(names[i], sizeof names[i], "%s_m%03d.png", (const char *[]){"mask", "orm", "normal"}[i % 3], i / 3);
        ims[i] = image_of(names[i], 64, 64, i % 3 == 0 ? 4 : 3);
        ims[i].role = i % 3 == 2 ? MB_PREVIEW_NORMAL : MB_PREVIEW_MAP;
    }
    mb_preview_sheet sh;
    mb_error err = {{0}};
    mb_preview_layout_input in = {ims, 57, 1, 0, "out"};
    assert_int_equal(mb_preview_layout(&in, &sh, &err), MB_OK);
    assert_int_equal(sh.tile, MB_PREVIEW_DEFAULT_TILE);
    assert_int_equal(sh.tile_count, 19 * (4 + 3 + 4) + 1);
    assert_disjoint(&sh);
    mb_preview_sheet_free(&sh);
    mb_preview_layout_input many = {ims, MANY, 1, 0, "out"};
    assert_int_equal(mb_preview_layout(&many, &sh, &err), MB_OK);
    assert_true(sh.tile < MB_PREVIEW_DEFAULT_TILE);
    assert_true(sh.height <= MB_PREVIEW_MAX_SIDE);
    assert_int_equal(sh.tile_count, 100 * (4 + 3 + 4) + 1);
    mb_preview_sheet_free(&sh);
    /* Given a side, the layout keeps it and says the sheet is too large. */
    many.tile = 256;
    assert_int_equal(mb_preview_layout(&many, &sh, &err), MB_ERR_USAGE);
    assert_non_null(strstr(err.message, "too large"));
    mb_preview_sheet_free(&sh);
    free(ims);
    free(names);
}

/* Everything at once: title, notes, a normal map (3 channels + RGB), non-square maps, the coverage
 * tile, a heat map, a one-channel image, and a difference image that spans 4 boxes and wraps. */
static void test_full_layout(void **state)
{
    (void)state;
    mb_preview_image ims[8] = {
        image_of("mask.png", 512, 256, 4),   image_of("normal.png", 512, 256, 3),
        image_of("coverage.exr", 512, 256, 1), image_of("miss.exr", 512, 256, 1),
        image_of("ao_rays.exr", 512, 256, 1), image_of("ao.exr", 512, 256, 1),
        image_of("mask.png.diff.png", 2048, 256, 1), image_of("cavity.exr", 512, 256, 2),
    };
    ims[0].notes[0] = "constant 0.5";
    ims[4].value_max = 64;
    ims[6].role = MB_PREVIEW_DIFF;
    mb_preview_layout_input in = {ims, 8, 1, 256, "out/  512 x 256"};
    mb_preview_sheet sh;
    mb_error err = {{0}};
    assert_int_equal(mb_preview_layout(&in, &sh, &err), MB_OK);
    const int band = 14 + 6 + 12 + 4, step = 256 + 8;
    assert_int_equal(sh.width, 8 + 4 * 256 + 3 * 8 + 8);
    assert_string_equal(sh.title, "out/  512 x 256");
    assert_rect(sh.title_band, 8, 8, sh.width - 16, MB_PREVIEW_TITLE_BAND);
    /* Rows: mask (4), normal (3 + RGB), cavity (2), then coverage, heat, ao.exr; then the diff. */
    assert_int_equal(sh.tile_count, 4 + 4 + 2 + 3 + 1);
    const int y0 = 8 + MB_PREVIEW_TITLE_BAND, row_h = band + 128 + 8;
    assert_rect(sh.tiles[0].picture, 8, y0 + band, 256, 128);
    assert_string_equal(sh.tiles[0].note, "constant 0.5");
    assert_string_equal(sh.tiles[4].label, "normal.png R normal.x");
    assert_string_equal(sh.tiles[6].label, "normal.png B normal.z");
    assert_int_equal(sh.tiles[7].kind, MB_TILE_RGB);
    assert_string_equal(sh.tiles[7].label, "normal.png RGB");
    assert_rect(sh.tiles[7].picture, 8 + 3 * step, y0 + row_h + band, 256, 128);
    assert_string_equal(sh.tiles[8].label, "cavity.exr R");
    assert_string_equal(sh.tiles[9].label, "cavity.exr G");
    const mb_preview_tile *cov = &sh.tiles[10], *heat = &sh.tiles[11], *ao = &sh.tiles[12], *diff = &sh.tiles[13];
    assert_int_equal(cov->kind, MB_TILE_COVERAGE);
    assert_int_equal(cov->image, 2);
    assert_int_equal(cov->miss_image, 3);
    assert_true(cov->wireframe);
    assert_string_equal(cov->label, "coverage, misses, UVs");
    assert_string_equal(cov->note, "magenta: miss  cyan: UVs");
    assert_rect(cov->picture, 8, y0 + 3 * row_h + band, 256, 128);
    assert_int_equal(heat->kind, MB_TILE_HEAT);
    assert_string_equal(heat->label, "ao_rays.exr rays/texel 0-64");
    assert_rect(heat->picture, 8 + step, y0 + 3 * row_h + band, 256, 128);
    assert_int_equal(ao->kind, MB_TILE_GRAY);
    assert_string_equal(ao->label, "ao.exr");
    /* 2048 x 256 is 8:1: 4 boxes (all the columns), so it wraps; it fits 4 * 256 + 3 * 8 wide. */
    assert_int_equal(diff->kind, MB_TILE_GRAY);
    assert_string_equal(diff->label, "diff mask.png.diff.png");
    assert_rect(diff->label_band, 8, y0 + 4 * row_h, 4 * 256 + 3 * 8, band);
    assert_rect(diff->picture, 8, y0 + 4 * row_h + band, 4 * 256 + 3 * 8, 131);
    assert_int_equal(sh.height, y0 + 4 * row_h + band + 131 + 8);
    assert_disjoint(&sh);
    mb_preview_sheet_free(&sh);
}

static void test_roles_and_errors(void **state)
{
    (void)state;
    const mb_layout *layout;
    const char *unit;
    assert_int_equal(mb_preview_role_of("out/mask.png", &layout, &unit), MB_PREVIEW_MAP);
    assert_ptr_equal(layout, mb_layout_find("hdrp-mask"));
    assert_int_equal(mb_preview_role_of("a/b/orm.TIF", &layout, NULL), MB_PREVIEW_MAP);
    assert_ptr_equal(layout, mb_layout_find("gltf-orm"));
    assert_int_equal(mb_preview_role_of("detail.png", &layout, NULL), MB_PREVIEW_MAP);
    assert_ptr_equal(layout, mb_layout_find("hdrp-detail"));
    assert_int_equal(mb_preview_role_of("paint.png", &layout, NULL), MB_PREVIEW_MAP);
    assert_null(layout);
    assert_int_equal(mb_preview_role_of("ao_rays.exr", NULL, &unit), MB_PREVIEW_HEAT);
    assert_string_equal(unit, "rays/texel");
    assert_int_equal(mb_preview_role_of("normal.png", NULL, NULL), MB_PREVIEW_NORMAL);
    assert_int_equal(mb_preview_role_of("coverage.exr", NULL, NULL), MB_PREVIEW_COVERAGE);
    assert_int_equal(mb_preview_role_of("miss.exr", NULL, NULL), MB_PREVIEW_MISS);
    assert_int_equal(mb_preview_role_of("model.gltf", NULL, NULL), MB_PREVIEW_NONE);
    assert_int_equal(mb_preview_role_of("report.json", NULL, NULL), MB_PREVIEW_NONE);
    assert_int_equal(mb_preview_role_of("out/preview.png", NULL, NULL), MB_PREVIEW_NONE);
    assert_int_equal(mb_preview_role_of("mask", NULL, NULL), MB_PREVIEW_NONE);

    mb_preview_sheet sh;
    mb_error err = {{0}};
    mb_preview_layout_input none = {NULL, 0, 0, 0, NULL};
    assert_int_equal(mb_preview_layout(&none, &sh, &err), MB_ERR_USAGE);
    mb_preview_image one = image_of("mask.png", 64, 64, 4);
    mb_preview_layout_input small = {&one, 1, 0, 32, NULL};
    assert_int_equal(mb_preview_layout(&small, &sh, &err), MB_ERR_USAGE);
    assert_non_null(strstr(err.message, "tile size 32"));
    mb_preview_sheet_free(&sh);
}

/* The sheet pixel of picture p at (i, j), channel k of RGB. */
static float sheet_at(const mb_image *sheet, mb_preview_rect p, int i, int j, int k)
{
    return sheet->pixels[((size_t)(p.y + j) * (size_t)sheet->width + (size_t)(p.x + i)) * 3 + (size_t)k];
}

/* A 64 x 64 mask map drawn at tile 64 (no resampling): each channel's tile holds that channel,
 * with A = 0.25 not multiplied into R, G, B on reading. */
static void test_draw_channels(void **state)
{
    (void)state;
    mb_test_scratch_dir("pack_preview");
    const int n = 64;
    mb_image mask = {n, n, 4, malloc(sizeof(float) * 4 * n * n)};
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            float *p = mask.pixels + 4 * (y * n + x);
            p[0] = 0.2f;
            p[1] = (float)x / (n - 1);
            p[2] = 0.6f;
            p[3] = 0.25f;
        }
    const char *mask_path = mb_test_path("mask.png"), *out = mb_test_path("preview.png");
    const mb_image_write_options wo = {MB_FORMAT_U8, 1, 0, 0, 0};
    mb_error err = {{0}};
    assert_int_equal(mb_image_write(mask_path, &mask, &wo, &err), MB_OK);
    mb_preview_options po = {0};
    po.tile = 64;
    mb_preview_sheet sh;
    const char *images[] = {mask_path, mb_test_path("report.json")};
    assert_int_equal(mb_preview_write(out, images, 2, &po, &sh, &err), MB_OK);
    assert_int_equal(sh.tile_count, 4);
    assert_true(mb_image_is_preview_sheet(out));
    assert_false(mb_image_is_preview_sheet(mask_path));
    mb_image sheet = {0};
    assert_int_equal(mb_image_read(out, &sheet, &err), MB_OK);
    assert_int_equal(sheet.width, sh.width);
    assert_int_equal(sheet.height, sh.height);
    assert_int_equal(sheet.channels, 3);
    const float tol = 0.6f / 255.0f;
    for (int j = 0; j < n; j += 7)
        for (int i = 0; i < n; i += 5)
            for (int k = 0; k < 3; ++k) {
                assert_true(fabsf(sheet_at(&sheet, sh.tiles[0].picture, i, j, k) - 0.2f) < tol);
                assert_true(fabsf(sheet_at(&sheet, sh.tiles[1].picture, i, j, k) - (float)i / (n - 1)) < tol);
                assert_true(fabsf(sheet_at(&sheet, sh.tiles[2].picture, i, j, k) - 0.6f) < tol);
                assert_true(fabsf(sheet_at(&sheet, sh.tiles[3].picture, i, j, k) - 0.25f) < tol);
            }
    /* The label band holds text: some pixels brighter than the background. */
    int bright = 0;
    const mb_preview_rect b = sh.tiles[1].label_band;
    for (int j = 0; j < b.height; ++j)
        for (int i = 0; i < b.width; ++i)
            bright += sheet.pixels[((size_t)(b.y + j) * (size_t)sheet.width + (size_t)(b.x + i)) * 3] > 0.6f;
    assert_true(bright > 20);
    mb_image_free(&sheet);
    mb_preview_sheet_free(&sh);
    free(mask.pixels);
}

/* Coverage 256 x 256 (the left quarter uncovered) with one missed texel, drawn at 64: the sheet
 * pixel over the miss is magenta, its neighbours grey, the uncovered part black. */
static void test_draw_miss(void **state)
{
    (void)state;
    mb_test_scratch_dir("pack_preview_miss");
    const int n = 256;
    mb_image cov = {n, n, 1, calloc((size_t)n * n, sizeof(float))};
    mb_image miss = {n, n, 1, calloc((size_t)n * n, sizeof(float))};
    for (int y = 0; y < n; ++y)
        for (int x = n / 4; x < n; ++x)
            cov.pixels[y * n + x] = 1.0f;
    miss.pixels[100 * n + 201] = 1.0f;
    const mb_image_write_options wo = {MB_FORMAT_FLOAT, 1, 0, 0, 0};
    mb_error err = {{0}};
    const char *paths[] = {mb_test_path("coverage.exr"), mb_test_path("miss.exr")};
    assert_int_equal(mb_image_write(paths[0], &cov, &wo, &err), MB_OK);
    assert_int_equal(mb_image_write(paths[1], &miss, &wo, &err), MB_OK);
    mb_preview_options po = {0};
    po.tile = 64;
    mb_preview_sheet sh;
    const char *out = mb_test_path("sheet.png");
    assert_int_equal(mb_preview_write(out, paths, 2, &po, &sh, &err), MB_OK);
    assert_int_equal(sh.tile_count, 1);
    assert_int_equal(sh.tiles[0].kind, MB_TILE_COVERAGE);
    const mb_preview_rect p = sh.tiles[0].picture;
    assert_rect(p, p.x, p.y, 64, 64);
    mb_image sheet = {0};
    assert_int_equal(mb_image_read(out, &sheet, &err), MB_OK);
    const float magenta[3] = {1, 0, 1};
    for (int k = 0; k < 3; ++k) {
        assert_true(fabsf(sheet_at(&sheet, p, 50, 25, k) - magenta[k]) < 1e-6f);
        assert_true(fabsf(sheet_at(&sheet, p, 51, 25, k) - 0.5f) < 1.0f / 255);
        assert_true(fabsf(sheet_at(&sheet, p, 50, 26, k) - 0.5f) < 1.0f / 255);
        assert_true(fabsf(sheet_at(&sheet, p, 5, 40, k)) < 1e-6f);
    }
    mb_image_free(&sheet);
    mb_preview_sheet_free(&sh);
    free(cov.pixels);
    free(miss.pixels);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_two_map_layout),
        cmocka_unit_test(test_full_layout),
        cmocka_unit_test(test_many_materials_layout),
        cmocka_unit_test(test_roles_and_errors),
        cmocka_unit_test(test_draw_channels),
        cmocka_unit_test(test_draw_miss),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
