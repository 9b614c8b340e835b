/* pack_image.c - image I/O through OIIO: round trips of every format and depth, the alpha
 * traps, linear metadata, dithering, atomic writes, and resizing. */
#define _XOPEN_SOURCE 700
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include "pack/image_oiio.h"
#include "test_util.h"

/* ---------------------------------------------------------------- helpers */

/* The scratch directory goes when the group ends (tests print what they compared on failure). */
static int group_setup(void **state)
{
    (void)state;
    return mb_test_scratch_dir("pack_image") ? 0 : -1;
}

static int one_line(const char *s)
{
    return s[0] && !strchr(s, '\n') && !strchr(s, '\r');
}

typedef struct format_case {
    const char *ext;
    mb_pixel_format format;
    double max;  /* integer code range; 0 for half/float */
} format_case;

static const format_case all_formats[] = {
    {"png", MB_FORMAT_U8, 255.0},    {"png", MB_FORMAT_U16, 65535.0}, {"exr", MB_FORMAT_HALF, 0},
    {"exr", MB_FORMAT_FLOAT, 0},     {"tif", MB_FORMAT_U8, 255.0},    {"tif", MB_FORMAT_U16, 65535.0},
    {"tiff", MB_FORMAT_FLOAT, 0},    {"tga", MB_FORMAT_U8, 255.0},
};

/* A value exactly representable in the format, different per texel and channel. */
static float test_value(const format_case *fc, int x, int y, int c)
{
    unsigned h = (unsigned)(x * 7919 + y * 104729 + c * 1299709 + x * y * 31);
    if (fc->max > 0)
        return (float)((double)(h % ((unsigned)fc->max + 1)) / fc->max);
    if (fc->format == MB_FORMAT_HALF)
        return (float)(h % 2049) / 1024.0f;  /* k/1024 up to 2: exact in half, beyond [0, 1] */
    return (float)sin(0.37 * h) * 3.0f;      /* any float, negative and above 1 kept */
}

/* ---------------------------------------------------------------- round trips */

static void test_round_trip_every_format(void **state)
{
    (void)state;
    const int W = 37, H = 23;  /* odd sizes; 23 rows span two write chunks */
    for (size_t f = 0; f < sizeof all_formats / sizeof all_formats[0]; ++f) {
        const format_case *fc = &all_formats[f];
        for (int ci = 0; ci < 3; ++ci) {
            const int C = (int[]){1, 3, 4}[ci];
            mb_image im = {W, H, C, malloc(sizeof(float) * W * H * C)};
            for (int y = 0; y < H; ++y)
                for (int x = 0; x < W; ++x)
                    for (int c = 0; c < C; ++c)
                        im.pixels[(y * W + x) * C + c] = test_value(fc, x, y, c);
            char name[64];
            snprintf(name, sizeof name, "rt_%zu_%d.%s", f, C, fc->ext);
            const char *path = mb_test_path(name);
            mb_image_write_options wo = {fc->format, 1, 0, 0, 0};
            mb_error err = {{0}};
            mb_result r = mb_image_write(path, &im, &wo, &err);
            if (r != MB_OK)
                print_error("write %s: %s\n", name, err.message);
            assert_int_equal(r, MB_OK);

            mb_image back = {0};
            assert_int_equal(mb_image_read(path, &back, &err), MB_OK);
            assert_int_equal(back.width, W);
            assert_int_equal(back.height, H);
            assert_int_equal(back.channels, C);
            for (int i = 0; i < W * H * C; ++i) {
                float want = im.pixels[i], got = back.pixels[i];
                if (fc->max > 0) {
                    /* the stored code is exact; the float read back is code/max within rounding */
                    long code_want = lround(want * fc->max), code_got = lround(got * fc->max);
                    if (code_want != code_got || fabs(got - want) > 1e-6)
                        print_error("%s C=%d texel %d: wrote %.9g read %.9g\n", name, C, i, want, got);
                    assert_int_equal(code_want, code_got);
                    assert_true(fabs(got - want) <= 1e-6);
                } else {
                    if (got != want)
                        print_error("%s C=%d texel %d: wrote %.9g read %.9g\n", name, C, i, want, got);
                    assert_true(got == want);
                }
            }
            mb_image_free(&back);
            assert_null(back.pixels);
            free(im.pixels);
        }
    }
    assert_int_equal(mb_test_temp_files(mb_test_scratch()), 0);
}

/* Integer formats clamp to [0, 1] and turn NaN into 0; float formats keep what they get. */
static void test_integer_formats_clamp(void **state)
{
    (void)state;
    float px[4] = {-0.5f, 1.5f, NAN, 0.25f};
    mb_image im = {4, 1, 1, px};
    mb_image_write_options wo = {MB_FORMAT_U16, 1, 0, 0, 0};
    mb_error err = {{0}};
    const char *path = mb_test_path("clamp.png");
    assert_int_equal(mb_image_write(path, &im, &wo, &err), MB_OK);
    mb_image back = {0};
    assert_int_equal(mb_image_read(path, &back, &err), MB_OK);
    assert_true(back.pixels[0] == 0.0f);
    assert_true(back.pixels[1] == 1.0f);
    assert_true(back.pixels[2] == 0.0f);
    assert_true(fabs(back.pixels[3] - 0.25f) < 1e-5);
    mb_image_free(&back);

    wo.format = MB_FORMAT_FLOAT;
    path = mb_test_path("noclamp.exr");
    assert_int_equal(mb_image_write(path, &im, &wo, &err), MB_OK);
    assert_int_equal(mb_image_read(path, &back, &err), MB_OK);
    assert_true(back.pixels[0] == -0.5f);
    assert_true(back.pixels[1] == 1.5f);
    mb_image_free(&back);
}

/* The unassociated-alpha trap: with A = 0.1 (and A = 0) RGB must come back unchanged, so
 * neither the writer divided by A nor the reader multiplied by it. */
static void test_alpha_does_not_touch_rgb(void **state)
{
    (void)state;
    static const format_case cases[] = {
        {"png", MB_FORMAT_U8, 255.0}, {"png", MB_FORMAT_U16, 65535.0}, {"tif", MB_FORMAT_U8, 255.0},
        {"tga", MB_FORMAT_U8, 255.0}, {"exr", MB_FORMAT_HALF, 0}};
    const int W = 16, H = 4;
    float px[16 * 4 * 4];
    for (int i = 0; i < W * H; ++i) {
        px[4 * i + 0] = (float)((i * 37) % 256) / 255.0f;
        px[4 * i + 1] = (float)((i * 91 + 3) % 256) / 255.0f;
        px[4 * i + 2] = (float)((i * 53 + 200) % 256) / 255.0f;
        px[4 * i + 3] = i < W ? 0.0f : 0.1f;
    }
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; ++k) {
        for (int i = 0; i < W * H; ++i)  /* exact in every case's format */
            for (int c = 0; c < 3; ++c)
                if (cases[k].format == MB_FORMAT_HALF)
                    px[4 * i + c] = roundf(px[4 * i + c] * 1024.0f) / 1024.0f;
        mb_image im = {W, H, 4, px};
        char name[32];
        snprintf(name, sizeof name, "alpha_%zu.%s", k, cases[k].ext);
        mb_image_write_options wo = {cases[k].format, 1, 0, 0, 0};
        mb_error err = {{0}};
        assert_int_equal(mb_image_write(mb_test_path(name), &im, &wo, &err), MB_OK);
        mb_image back = {0};
        assert_int_equal(mb_image_read(mb_test_path(name), &back, &err), MB_OK);
        assert_int_equal(back.channels, 4);
        for (int i = 0; i < W * H; ++i) {
            for (int c = 0; c < 3; ++c) {
                float want = px[4 * i + c], got = back.pixels[4 * i + c];
                if (fabs(want - got) > 1e-6)
                    print_error("%s texel %d ch %d (A=%g): wrote %g read %g\n", name, i, c,
                                px[4 * i + 3], want, got);
                assert_true(fabs(want - got) <= 1e-6);
            }
            double tol = cases[k].max > 0 ? 0.5 / cases[k].max + 1e-6 : 1e-3;
            assert_true(fabs(back.pixels[4 * i + 3] - px[4 * i + 3]) <= tol);
        }
        mb_image_free(&back);
    }
}

/* ---------------------------------------------------------------- PNG metadata */

static uint32_t be32(const unsigned char *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

/* Walks the chunk list; asserts the structure is sound and no colour chunk is present. */
static void check_png_chunks(const char *path, int want_color_type, int want_depth)
{
    size_t n;
    unsigned char *d = mb_test_read_file(path, &n);
    static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    assert_true(n > 8 && !memcmp(d, sig, 8));
    size_t pos = 8;
    int saw_ihdr = 0, saw_iend = 0, saw_idat = 0;
    while (pos + 12 <= n) {
        uint32_t len = be32(d + pos);
        char type[5] = {(char)d[pos + 4], (char)d[pos + 5], (char)d[pos + 6], (char)d[pos + 7], 0};
        assert_true(pos + 12 + len <= n);
        if (!strcmp(type, "IHDR")) {
            saw_ihdr = 1;
            assert_int_equal(d[pos + 8 + 8], want_depth);
            assert_int_equal(d[pos + 8 + 9], want_color_type);
        }
        saw_idat |= !strcmp(type, "IDAT");
        saw_iend |= !strcmp(type, "IEND");
        if (!strcmp(type, "sRGB") || !strcmp(type, "gAMA") || !strcmp(type, "iCCP") ||
            !strcmp(type, "cHRM"))
            print_error("%s: has a %s chunk\n", path, type);
        assert_false(!strcmp(type, "sRGB") || !strcmp(type, "gAMA") || !strcmp(type, "iCCP") ||
                     !strcmp(type, "cHRM"));
        pos += 12 + len;
    }
    assert_true(saw_ihdr && saw_idat && saw_iend);
    assert_int_equal(pos, n);
    free(d);
}

static void test_png_has_no_colour_chunks(void **state)
{
    (void)state;
    float px[8 * 8 * 4];
    for (int i = 0; i < 8 * 8 * 4; ++i)
        px[i] = (float)(i % 7) / 6.0f;
    mb_error err = {{0}};
    static const struct {
        int channels;
        mb_pixel_format format;
        int color_type, depth;
    } cases[] = {{1, MB_FORMAT_U8, 0, 8}, {3, MB_FORMAT_U8, 2, 8}, {4, MB_FORMAT_U8, 6, 8},
                 {4, MB_FORMAT_U16, 6, 16}, {4, MB_FORMAT_DEFAULT, 6, 8}};
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; ++k) {
        mb_image im = {8, 8, cases[k].channels, px};
        mb_image_write_options wo = {cases[k].format, 0, 3, 0, 0};
        char name[32];
        snprintf(name, sizeof name, "chunks_%zu.png", k);
        assert_int_equal(mb_image_write(mb_test_path(name), &im, &wo, &err), MB_OK);
        check_png_chunks(mb_test_path(name), cases[k].color_type, cases[k].depth);
    }
}

/* --png-compression trades time for size only: levels 1, 6 (the default, also for 0) and 9 of a
 * 128 x 128 RGBA image read back to the same pixels, and level 9's file is smaller than level
 * 1's (the image has smooth gradients zlib packs better at higher levels). */
static void test_png_compression_keeps_pixels(void **state)
{
    (void)state;
    enum { W = 128 };
    static float px[W * W * 4];
    for (int y = 0; y < W; ++y)
        for (int x = 0; x < W; ++x)
            for (int c = 0; c < 4; ++c)
                px[4 * (y * W + x) + c] = (float)((x * (c + 1) + y * (3 - c)) % 256) / 255.0f;
    mb_error err = {{0}};
    /* The last case is level 6 with every row unfiltered (png_unfiltered): the same pixels too. */
    const int levels[] = {1, 0, 6, 9, 6}, unfiltered[] = {0, 0, 0, 0, 1};
    size_t bytes[5];
    mb_image first = {0};
    for (size_t k = 0; k < 5; ++k) {
        mb_image im = {W, W, 4, px};
        mb_image_write_options wo = {MB_FORMAT_U8, 1, 0, levels[k], unfiltered[k]};
        char name[32];
        snprintf(name, sizeof name, "level_%zu.png", k);
        assert_int_equal(mb_image_write(mb_test_path(name), &im, &wo, &err), MB_OK);
        free(mb_test_read_file(mb_test_path(name), &bytes[k]));
        mb_image back;
        assert_int_equal(mb_image_read(mb_test_path(name), &back, &err), MB_OK);
        if (k == 0)
            first = back;
        else {
            assert_memory_equal(back.pixels, first.pixels, sizeof(float) * W * W * 4);
            mb_image_free(&back);
        }
    }
    mb_image_free(&first);
    assert_int_equal(bytes[1], bytes[2]); /* 0 is the default, 6 */
    assert_true(bytes[3] < bytes[0]);
    assert_true(bytes[4] != bytes[2]); /* the unfiltered rows took effect (a gradient filters well) */
}

/* ---------------------------------------------------------------- dithering */

static void fill_constant(void *user, int y, float *row)
{
    (void)y;
    const float *v = user;
    for (int i = 0; i < 64 * 4; ++i)
        row[i] = *v;
}

static void test_dither_deterministic_and_unbiased(void **state)
{
    (void)state;
    const float value = 0.5012f;
    const char *exts[] = {"png", "tga", "tif"};
    for (int e = 0; e < 3; ++e) {
        char a[32], b[32], c[32], plain[32];
        snprintf(a, sizeof a, "dither_a.%s", exts[e]);
        snprintf(b, sizeof b, "dither_b.%s", exts[e]);
        snprintf(c, sizeof c, "dither_c.%s", exts[e]);
        snprintf(plain, sizeof plain, "plain.%s", exts[e]);
        mb_error err = {{0}};
        mb_image_write_options wo = {MB_FORMAT_U8, 0, 7, 0, 0};
        assert_int_equal(mb_image_write_rows(mb_test_path(a), 64, 64, 4, fill_constant, (void *)&value, &wo, &err), MB_OK);
        assert_int_equal(mb_image_write_rows(mb_test_path(b), 64, 64, 4, fill_constant, (void *)&value, &wo, &err), MB_OK);
        wo.dither_seed = 8;
        assert_int_equal(mb_image_write_rows(mb_test_path(c), 64, 64, 4, fill_constant, (void *)&value, &wo, &err), MB_OK);
        size_t na, nb, nc;
        unsigned char *da = mb_test_read_file(mb_test_path(a), &na), *db = mb_test_read_file(mb_test_path(b), &nb),
                      *dc = mb_test_read_file(mb_test_path(c), &nc);
        assert_int_equal(na, nb);
        assert_memory_equal(da, db, na);  /* same input + seed: same bits */
        assert_true(na != nc || memcmp(da, dc, na) != 0);  /* another seed: another pattern */
        free(da), free(db), free(dc);

        mb_image back = {0};
        assert_int_equal(mb_image_read(mb_test_path(a), &back, &err), MB_OK);
        for (int ch = 0; ch < 4; ++ch) {  /* every channel, the fourth (smoothness) included */
            int lo = 0, hi = 0;
            double sum = 0;
            for (int i = 0; i < 64 * 64; ++i) {
                long code = lround(back.pixels[4 * i + ch] * 255.0);
                assert_true(code == 127 || code == 128);
                lo += code == 127;
                hi += code == 128;
                sum += back.pixels[4 * i + ch];
            }
            double mean = sum / (64 * 64);
            if (fabs(mean - value) > 0.001 || !lo || !hi)
                print_error("%s ch %d: %d x 127, %d x 128, mean %.5f\n", a, ch, lo, hi, mean);
            assert_true(lo > 0 && hi > 0);
            assert_true(fabs(mean - value) <= 0.001);
        }
        mb_image_free(&back);

        wo.no_dither = 1;
        assert_int_equal(mb_image_write_rows(mb_test_path(plain), 64, 64, 4, fill_constant, (void *)&value, &wo, &err), MB_OK);
        assert_int_equal(mb_image_read(mb_test_path(plain), &back, &err), MB_OK);
        for (int i = 0; i < 64 * 64 * 4; ++i)
            assert_int_equal(lround(back.pixels[i] * 255.0), 128);  /* 127.806 rounds to 128 */
        mb_image_free(&back);
    }
}

/* Dither moves a value by less than half a step: 0 and 1 (unoccluded AO, pure metal) stay exact. */
static void test_dither_keeps_exact_ends(void **state)
{
    (void)state;
    const float values[2] = {0.0f, 1.0f};
    for (int k = 0; k < 2; ++k) {
        mb_error err = {{0}};
        mb_image_write_options wo = {MB_FORMAT_U8, 0, 11, 0, 0};
        assert_int_equal(mb_image_write_rows(mb_test_path("ends.png"), 64, 64, 4, fill_constant,
                                             (void *)&values[k], &wo, &err), MB_OK);
        mb_image back = {0};
        assert_int_equal(mb_image_read(mb_test_path("ends.png"), &back, &err), MB_OK);
        for (int i = 0; i < 64 * 64 * 4; ++i)
            assert_true(back.pixels[i] == values[k]);
        mb_image_free(&back);
    }
}

/* ---------------------------------------------------------------- streaming and errors */

typedef struct row_log {
    int width, channels, next, calls, out_of_order;
} row_log;

static void logged_rows(void *user, int y, float *row)
{
    row_log *log = user;
    log->out_of_order += y != log->next;
    log->next = y + 1;
    log->calls++;
    for (int i = 0; i < log->width * log->channels; ++i)
        row[i] = (float)y / 100.0f;
}

static void test_rows_streamed_in_order(void **state)
{
    (void)state;
    row_log log = {50, 3, 0, 0, 0};
    mb_error err = {{0}};
    mb_image_write_options wo = {MB_FORMAT_FLOAT, 0, 0, 0, 0};
    assert_int_equal(mb_image_write_rows(mb_test_path("rows.exr"), 50, 100, 3, logged_rows, &log, &wo, &err), MB_OK);
    assert_int_equal(log.calls, 100);
    assert_int_equal(log.out_of_order, 0);
    mb_image back = {0};
    assert_int_equal(mb_image_read(mb_test_path("rows.exr"), &back, &err), MB_OK);
    for (int y = 0; y < 100; ++y)  /* top row first */
        assert_true(back.pixels[(size_t)y * 50 * 3] == (float)y / 100.0f);
    mb_image_free(&back);
}

static void test_bad_output_paths(void **state)
{
    (void)state;
    float px[4] = {0.1f, 0.2f, 0.3f, 0.4f};
    mb_image im = {2, 2, 1, px};
    mb_error err = {{0}};

    const char *missing = mb_test_path("no/such/dir/out.png");
    assert_int_equal(mb_image_write(missing, &im, NULL, &err), MB_ERR_OUTPUT);
    assert_true(one_line(err.message));
    assert_non_null(strstr(err.message, "out.png"));
    struct stat st;
    assert_int_not_equal(stat(mb_test_path("no"), &st), 0);

    const char *dir = mb_test_path("a_directory.png");
    assert_int_equal(mkdir(dir, 0777), 0);
    memset(&err, 0, sizeof err);
    assert_int_equal(mb_image_write(dir, &im, NULL, &err), MB_ERR_OUTPUT);
    assert_non_null(strstr(err.message, "a_directory.png"));
    assert_int_equal(stat(dir, &st), 0);
    assert_true(S_ISDIR(st.st_mode));
    assert_int_equal(mb_test_temp_files(mb_test_scratch()), 0);

    /* Depths a format cannot hold and unknown extensions are usage errors, named clearly. */
    static const struct {
        const char *name;
        mb_pixel_format format;
    } bad[] = {{"x.tga", MB_FORMAT_U16}, {"x.tga", MB_FORMAT_HALF}, {"x.tga", MB_FORMAT_FLOAT},
               {"x.png", MB_FORMAT_HALF}, {"x.exr", MB_FORMAT_U8}, {"x.jpg", MB_FORMAT_U8},
               {"noext", MB_FORMAT_DEFAULT}};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; ++k) {
        mb_image_write_options wo = {bad[k].format, 0, 0, 0, 0};
        memset(&err, 0, sizeof err);
        assert_int_equal(mb_image_write(mb_test_path(bad[k].name), &im, &wo, &err), MB_ERR_USAGE);
        assert_non_null(strstr(err.message, bad[k].name));
        assert_int_not_equal(stat(mb_test_path(bad[k].name), &st), 0);
    }
    assert_int_equal(mb_test_temp_files(mb_test_scratch()), 0);
}

/* A write that fails half way (the file-size limit makes the OS refuse more bytes) removes its
 * temporary and leaves the file already at the final path untouched. */
static void test_failed_write_keeps_existing_file(void **state)
{
    (void)state;
    static const char *names[] = {"keep.exr", "keep.png", "keep.tif"};
    for (int k = 0; k < 3; ++k) {
        const char *path = mb_test_path(names[k]);
        float small[4] = {0.25f, 0.5f, 0.75f, 1.0f};
        mb_image im = {2, 2, 1, small};
        mb_error err = {{0}};
        mb_image_write_options wo = {MB_FORMAT_DEFAULT, 1, 0, 0, 0};
        assert_int_equal(mb_image_write(path, &im, &wo, &err), MB_OK);
        size_t n0;
        unsigned char *before = mb_test_read_file(path, &n0);

        /* Too-deep request: refused before anything is written. */
        mb_image_write_options bad = {MB_FORMAT_U8, 0, 0, 0, 0};
        if (k == 0)
            assert_int_equal(mb_image_write(path, &im, &bad, &err), MB_ERR_USAGE);

        /* Noise does not compress: 256 x 256 x 4 floats is far above the 16 KB limit. */
        const int W = 256, H = 256;
        mb_image big = {W, H, 4, malloc(sizeof(float) * W * H * 4)};
        uint32_t s = 12345;
        for (int i = 0; i < W * H * 4; ++i) {
            s = s * 1664525u + 1013904223u;
            big.pixels[i] = (float)(s >> 8) / 16777216.0f;
        }
        struct rlimit old;
        assert_int_equal(getrlimit(RLIMIT_FSIZE, &old), 0);
        void (*old_handler)(int) = signal(SIGXFSZ, SIG_IGN);
        struct rlimit lim = {16384, old.rlim_max};
        assert_int_equal(setrlimit(RLIMIT_FSIZE, &lim), 0);
        memset(&err, 0, sizeof err);
        mb_image_write_options fo = {k == 0 ? MB_FORMAT_FLOAT : MB_FORMAT_U16, 1, 0, 0, 0};
        mb_result r = mb_image_write(path, &big, &fo, &err);
        assert_int_equal(setrlimit(RLIMIT_FSIZE, &old), 0);
        signal(SIGXFSZ, old_handler);
        if (r != MB_ERR_OUTPUT)
            print_error("%s: expected an output error, got %d (%s)\n", names[k], r, err.message);
        assert_int_equal(r, MB_ERR_OUTPUT);
        assert_true(one_line(err.message));
        assert_non_null(strstr(err.message, names[k]));

        size_t n1;
        unsigned char *after = mb_test_read_file(path, &n1);
        assert_int_equal(n0, n1);
        assert_memory_equal(before, after, n0);
        assert_int_equal(mb_test_temp_files(mb_test_scratch()), 0);
        free(before), free(after), free(big.pixels);
    }
}

static void test_read_errors(void **state)
{
    (void)state;
    mb_image im = {0};
    mb_error err = {{0}};
    assert_int_equal(mb_image_read(mb_test_path("missing.png"), &im, &err), MB_ERR_INPUT);
    assert_non_null(strstr(err.message, "missing.png"));
    assert_true(one_line(err.message));
    assert_null(im.pixels);

    mb_test_write_text(mb_test_path("junk.png"), "this is not\na PNG file\n");
    memset(&err, 0, sizeof err);
    assert_int_equal(mb_image_read(mb_test_path("junk.png"), &im, &err), MB_ERR_INPUT);
    assert_non_null(strstr(err.message, "junk.png"));
    assert_true(one_line(err.message));

    memset(&err, 0, sizeof err);
    assert_int_equal(mb_image_read(mb_test_scratch(), &im, &err), MB_ERR_INPUT);
    assert_true(one_line(err.message));
}

static void test_info_and_channel_range(void **state)
{
    (void)state;
    float px[3 * 2 * 4];
    for (int i = 0; i < 24; ++i)
        px[i] = (float)i / 255.0f;
    mb_image im = {3, 2, 4, px};
    mb_error err = {{0}};
    mb_image_write_options wo = {MB_FORMAT_U8, 1, 0, 0, 0};
    assert_int_equal(mb_image_write(mb_test_path("info.png"), &im, &wo, &err), MB_OK);
    int w = 0, h = 0, c = 0;
    assert_int_equal(mb_image_info(mb_test_path("info.png"), &w, &h, &c, NULL, &err), MB_OK);
    assert_int_equal(w, 3);
    assert_int_equal(h, 2);
    assert_int_equal(c, 4);
    mb_image part = {0};
    assert_int_equal(mb_image_read_channels(mb_test_path("info.png"), 1, 3, &part, &err), MB_OK);
    assert_int_equal(part.channels, 2);
    for (int i = 0; i < 6; ++i) {
        assert_true(fabs(part.pixels[2 * i] - px[4 * i + 1]) < 1e-6);
        assert_true(fabs(part.pixels[2 * i + 1] - px[4 * i + 2]) < 1e-6);
    }
    mb_image_free(&part);
    assert_int_equal(mb_image_read_channels(mb_test_path("info.png"), 2, 5, &part, &err), MB_ERR_INPUT);
}

/* ---------------------------------------------------------------- resize */

static void test_resize(void **state)
{
    (void)state;
    float px[8 * 8 * 2];
    for (int i = 0; i < 64; ++i) {
        px[2 * i] = 0.3f;
        px[2 * i + 1] = (float)(i % 8) / 7.0f;  /* a ramp along x */
    }
    mb_image src = {8, 8, 2, px}, dst = {0};
    mb_error err = {{0}};
    assert_int_equal(mb_image_resize(&src, 20, 12, &dst, &err), MB_OK);
    assert_int_equal(dst.width, 20);
    assert_int_equal(dst.height, 12);
    assert_int_equal(dst.channels, 2);
    for (int y = 0; y < 12; ++y) {
        assert_true(fabsf(dst.pixels[2 * (y * 20)] - 0.3f) < 1e-4f);
        /* the ramp still rises from left to right */
        assert_true(dst.pixels[2 * (y * 20 + 19) + 1] > dst.pixels[2 * (y * 20) + 1] + 0.5f);
    }
    mb_image_free(&dst);
    assert_int_equal(mb_image_resize(&src, 0, 4, &dst, &err), MB_ERR_USAGE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_trip_every_format),
        cmocka_unit_test(test_integer_formats_clamp),
        cmocka_unit_test(test_alpha_does_not_touch_rgb),
        cmocka_unit_test(test_png_compression_keeps_pixels),
        cmocka_unit_test(test_png_has_no_colour_chunks),
        cmocka_unit_test(test_dither_deterministic_and_unbiased),
        cmocka_unit_test(test_dither_keeps_exact_ends),
        cmocka_unit_test(test_rows_streamed_in_order),
        cmocka_unit_test(test_bad_output_paths),
        cmocka_unit_test(test_failed_write_keeps_existing_file),
        cmocka_unit_test(test_read_errors),
        cmocka_unit_test(test_info_and_channel_range),
        cmocka_unit_test(test_resize),
    };
    return cmocka_run_group_tests(tests, group_setup, mb_test_scratch_teardown);
}
