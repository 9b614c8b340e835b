/* pack_source.c - channel source expressions (pack/source.c, pack/source_images.c): the
 * grammar, its errors and hints, the signal set, constant folding, and evaluation against
 * hand-made signal planes and images with values computed here independently. */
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

#include "maskbake.h"
#include "test_util.h"
#include "core/suggest.h"

static int group_setup(void **state)
{
    (void)state;
    return mb_test_scratch_dir("pack_source") ? 0 : -1;
}

static mb_source_expr parse_ok(const char *text, const mb_source_parse_options *o)
{
    mb_source_expr e;
    mb_error err = {{0}};
    int column = -1;
    mb_result r = mb_source_parse(text, o, &e, &column, &err);
    if (r != MB_OK)
        print_error("'%s': %s\n", text, err.message);
    assert_int_equal(r, MB_OK);
    assert_int_equal(column, 0);
    assert_string_equal(e.text, text);
    return e;
}

static const mb_source_node *root(const mb_source_expr *e)
{
    assert_true(e->node_count > 0);
    return &e->nodes[e->node_count - 1];
}

static void test_primaries(void **state)
{
    (void)state;
    mb_source_expr e;
    float v = -1;

    e = parse_ok("0.25", NULL);
    assert_true(mb_source_is_constant(&e, &v) && v == 0.25f);
    assert_int_equal(e.signals, 0);
    mb_source_free(&e);
    e = parse_ok(" 1 ", NULL);
    assert_true(mb_source_is_constant(&e, &v) && v == 1.0f);
    mb_source_free(&e);

    e = parse_ok("ao", NULL);
    assert_int_equal(root(&e)->op, MB_SRC_SIGNAL);
    assert_int_equal(root(&e)->signal, MB_SIG_AO);
    assert_int_equal(e.signals, MB_SIGNAL_BIT(MB_SIG_AO));
    assert_false(mb_source_is_constant(&e, NULL));
    mb_source_free(&e);

    /* Every signal name reads as that signal. */
    for (int s = 0; s < MB_SIG_COUNT; ++s) {
        e = parse_ok(mb_signal_name((mb_signal)s), NULL);
        assert_int_equal(root(&e)->signal, s);
        assert_int_equal(e.signals, MB_SIGNAL_BIT(s));
        mb_source_free(&e);
    }

    /* normal-variance on a smoothness channel is the filtered smoothness, elsewhere the spread. */
    const mb_source_parse_options smooth = {1, 0, NULL};
    e = parse_ok("normal-variance", &smooth);
    assert_int_equal(e.signals, MB_SIGNAL_BIT(MB_SIG_FILTERED_SMOOTHNESS));
    mb_source_free(&e);
    e = parse_ok("normal-variance", NULL);
    assert_int_equal(e.signals, MB_SIGNAL_BIT(MB_SIG_NORMAL_VARIANCE));
    mb_source_free(&e);

    /* Images and the old pack modifiers. */
    e = parse_ok("rough.png", NULL);
    assert_int_equal(root(&e)->op, MB_SRC_IMAGE);
    assert_int_equal(e.image_count, 1);
    assert_string_equal(e.images[0].path, "rough.png");
    assert_int_equal(e.images[0].channel, -1);
    mb_source_free(&e);
    e = parse_ok("rough.png:invert", NULL);
    assert_int_equal(root(&e)->op, MB_SRC_INVERT);
    assert_int_equal(e.nodes[root(&e)->args[0]].op, MB_SRC_IMAGE);
    assert_string_equal(e.images[0].path, "rough.png");
    mb_source_free(&e);
    e = parse_ok("packed.tga:g:invert", NULL);
    assert_int_equal(root(&e)->op, MB_SRC_INVERT);
    assert_int_equal(e.images[0].channel, 1);
    mb_source_free(&e);
    e = parse_ok("packed.tga:invert:a", NULL);
    assert_int_equal(e.images[0].channel, 3);
    mb_source_free(&e);
    e = parse_ok("maps:v2/ao.png", NULL); /* a colon inside the path that is no modifier stays */
    assert_string_equal(e.images[0].path, "maps:v2/ao.png");
    mb_source_free(&e);
    e = parse_ok("./1", NULL);
    assert_false(mb_source_is_constant(&e, NULL));
    assert_string_equal(e.images[0].path, "./1");
    mb_source_free(&e);
    e = parse_ok("my maps/ao, old.png", NULL); /* a whole source may hold spaces and commas */
    assert_string_equal(e.images[0].path, "my maps/ao, old.png");
    mb_source_free(&e);
    e = parse_ok("min('a b,c', \"x\":g)", NULL); /* quoted paths are images whatever they hold */
    assert_int_equal(e.image_count, 2);
    assert_string_equal(e.images[0].path, "a b,c");
    assert_string_equal(e.images[1].path, "x");
    assert_int_equal(e.images[1].channel, 1);
    mb_source_free(&e);
    e = parse_ok("ao:invert", NULL); /* :invert is sugar on any primary */
    assert_int_equal(root(&e)->op, MB_SRC_INVERT);
    mb_source_free(&e);
    e = parse_ok("0.25:invert", NULL);
    assert_true(mb_source_is_constant(&e, &v) && v == 0.75f);
    mb_source_free(&e);

    /* Relative image paths resolve against base_dir; absolute ones stay. */
    const mb_source_parse_options based = {0, 0, "/jobs/a"};
    e = parse_ok("mul(maps/m.png, /abs/n.png)", &based);
    assert_string_equal(e.images[0].path, "/jobs/a/maps/m.png");
    assert_string_equal(e.images[1].path, "/abs/n.png");
    mb_source_free(&e);

    /* One (path, channel) pair is read once however often it appears. */
    e = parse_ok("max(m.png:r, mul(m.png:r, m.png:g))", NULL);
    assert_int_equal(e.image_count, 2);
    mb_source_free(&e);
}

static void test_functions_and_folding(void **state)
{
    (void)state;
    mb_source_expr e;
    float v = -1;
    e = parse_ok("min(normal-variance, invert(material.roughness))", NULL);
    assert_int_equal(e.signals, MB_SIGNAL_BIT(MB_SIG_NORMAL_VARIANCE) | MB_SIGNAL_BIT(MB_SIG_MATERIAL_ROUGHNESS));
    assert_int_equal(root(&e)->op, MB_SRC_MIN);
    mb_source_free(&e);
    e = parse_ok("  remap ( curvature , 0.4 , 0.6 ) ", NULL);
    assert_int_equal(root(&e)->op, MB_SRC_REMAP);
    assert_true(root(&e)->params[0] == 0.4f && root(&e)->params[1] == 0.6f);
    mb_source_free(&e);
    e = parse_ok("gamma(ao, 2.2)", NULL); /* parameters are plain numbers, not [0, 1] constants */
    assert_true(root(&e)->params[0] == 2.2f);
    mb_source_free(&e);

    /* Constant sub-expressions fold to one node with the evaluator's value. */
    e = parse_ok("invert(0.25)", NULL);
    assert_true(mb_source_is_constant(&e, &v) && v == 0.75f);
    mb_source_free(&e);
    e = parse_ok("mul(0.5, max(0.2, invert(0.9)))", NULL);
    assert_true(mb_source_is_constant(&e, &v) && fabsf(v - 0.1f) < 1e-7f);
    mb_source_free(&e);
    e = parse_ok("remap(0.5, 0.25, 0.75)", NULL);
    assert_true(mb_source_is_constant(&e, &v) && v == 0.5f);
    mb_source_free(&e);
    e = parse_ok("mul(ao, invert(0.25))", NULL); /* partly constant: the constant part folds */
    assert_int_equal(e.node_count, 3);
    assert_int_equal(e.nodes[1].op, MB_SRC_CONSTANT);
    assert_true(e.nodes[1].value == 0.75f);
    mb_source_free(&e);
    /* A constant expression reads no signal: a mask map whose G is one needs no AO pass. */
    e = parse_ok("min(1, invert(0))", NULL);
    assert_int_equal(e.signals, 0);
    mb_source_free(&e);
}

typedef struct bad_case {
    const char *text;
    const char *message;   /* a substring of the error */
    int column;
    int no_signals;
} bad_case;

static void test_errors(void **state)
{
    (void)state;
    static const bad_case cases[] = {
        {"normal-varience", "unknown signal 'normal-varience' (did you mean 'normal-variance'?)", 1, 0},
        {"min(normal-varience, 1)", "unknown signal 'normal-varience' (did you mean 'normal-variance'?) at column 5 of "
                                    "'min(normal-varience, 1)'", 5, 0},
        {"vertex-colour.r", "did you mean 'vertex-color.r'?", 1, 0},
        {"curvtaure", "did you mean 'curvature'?", 1, 0},
        {"AO", "did you mean 'ao'?", 1, 0},
        {"invers(ao)", "unknown function 'invers' (did you mean 'invert'?)", 1, 0},
        {"blur(ao)", "unknown function 'blur' (invert, remap", 1, 0},
        {"metal", "unknown source 'metal'", 1, 0},
        {"remap(ao, 0.5)", "remap takes 3 arguments: remap(x, lo, hi)", 14, 0},
        {"remap(ao, 0.5, 0.5)", "lo and hi must differ", 1, 0},
        {"remap(ao, x, 1)", "remap: lo must be a number, not 'x'", 11, 0},
        {"smoothstep(ao, 1, 1)", "a and b must differ", 1, 0},
        {"gamma(ao, 0)", "g must be > 0", 1, 0},
        {"gamma(ao, -1)", "g must be > 0", 1, 0},
        {"mul(ao)", "mul takes 2 arguments: mul(a, b)", 7, 0},
        {"invert(ao, 1)", "invert takes 1 argument: invert(x)", 10, 0},
        {"min(ao, 1", "expected ')' to close min(", 10, 0},
        {"min(ao,, 1)", "expected a source", 8, 0},
        {"min(ao, 1) x", "unexpected 'x' after the source", 12, 0},
        {"min(ao, 1.5)", "constant 1.5 is outside [0, 1]", 9, 0},
        {"1.5", "constant 1.5 is outside [0, 1]", 1, 0},
        {"-0.1", "outside [0, 1]", 1, 0},
        {"inf", "unknown source 'inf'", 1, 0},
        {"", "empty source", 1, 0},
        {"   ", "empty source", 4, 0},
        {"x.png:r:g", "more than one channel selected", 6, 0},
        {"x.png:invert:invert", "':invert' given twice", 6, 0},
        {"ao:r", "':r' selects an image channel, but 'ao' is a signal", 1, 0},
        {"0.5:g", "but 0.5 is a constant", 1, 0},
        {"min('x.png, ao)", "unterminated quote", 5, 0},
        {"'x.png'junk", "unexpected 'junk' after the quoted path", 8, 0},
        {"''", "empty image path", 1, 0},
        {"ao", "'ao' is a baked signal, and pack reads constants and images only", 1, 1},
        {"metal", "write ./metal for a file without an extension", 1, 1},
        {"min(normal-varience, 1)", "'normal-varience' is neither a constant", 5, 1},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; ++k) {
        const bad_case *c = &cases[k];
        const mb_source_parse_options o = {0, c->no_signals, NULL};
        mb_source_expr e;
        memset(&e, 0x5a, sizeof e);
        mb_error err = {{0}};
        int column = -1;
        mb_result r = mb_source_parse(c->text, &o, &e, &column, &err);
        if (r != MB_ERR_USAGE || !strstr(err.message, c->message) || column != c->column)
            print_error("'%s': result %d, column %d, message \"%s\"; expected \"%s\" at %d\n", c->text, (int)r,
                        column, err.message, c->message, c->column);
        assert_int_equal(r, MB_ERR_USAGE);
        assert_non_null(strstr(err.message, c->message));
        assert_int_equal(column, c->column);
        assert_null(strchr(err.message, '\n'));
        assert_int_equal(e.node_count, 0); /* zeroed on failure */
        assert_null(e.nodes);
    }
    /* A whole-text token carries no column in the message; a part of one does. */
    mb_error err = {{0}};
    mb_source_expr e;
    assert_int_equal(mb_source_parse("normal-varience", NULL, &e, NULL, &err), MB_ERR_USAGE);
    assert_null(strstr(err.message, "column"));

    /* Nesting is bounded: a hostile source cannot exhaust the stack. */
    char deep[2048] = "";
    for (int i = 0; i < 100; ++i)
        strcat(deep, "invert(");
    strcat(deep, "ao");
    for (int i = 0; i < 100; ++i)
        strcat(deep, ")");
    assert_int_equal(mb_source_parse(deep, NULL, &e, NULL, &err), MB_ERR_USAGE);
    assert_non_null(strstr(err.message, "nested"));
}

static void test_suggestions(void **state)
{
    (void)state;
    assert_int_equal(mb_edit_distance("normal-varience", "normal-variance"), 1);
    assert_int_equal(mb_edit_distance("curvtaure", "curvature"), 1); /* a transposition is one edit */
    assert_int_equal(mb_edit_distance("", "ao"), 2);
    assert_int_equal(mb_edit_distance("AO", "ao"), 0);
    assert_int_equal(mb_edit_distance("kitten", "sitting"), 3);
    static const char *const names[] = {"samples", "seed", "size"};
    assert_string_equal(mb_closest_name("sampels", names, 3), "samples");
    assert_string_equal(mb_closest_name("sise", names, 3), "size");
    assert_null(mb_closest_name("threads", names, 3));
    assert_null(mb_closest_name("x", names, 3)); /* one letter is no word to correct */
    static const char *const ao[] = {"ao"};
    assert_string_equal(mb_closest_name_within("a", ao, 1, 1), "ao"); /* the caller's limit alone */
    assert_null(mb_closest_name_within("abc", ao, 1, 1));
    assert_string_equal(mb_closest_name_within("sampels", names, 3, 1), "samples");
}

/* ---------------------------------------------------------------- evaluation */

#define W 5
#define H 3

static float ao_at(int i) { return (float)i / (float)(W * H - 1); }
static float curv_at(int i) { return (float)((i * 7) % 11) / 10.0f; }

static float clamp01(double v) { return v > 0 ? (v < 1 ? (float)v : 1.0f) : 0.0f; }

/* Evaluates text over the two planes and compares every texel with want(ao, curvature). */
static void expect_eval(const char *text, double (*want)(double ao, double curv))
{
    float ao[W * H], curv[W * H], out[W * H];
    for (int i = 0; i < W * H; ++i) {
        ao[i] = ao_at(i);
        curv[i] = curv_at(i);
    }
    mb_source_expr e = parse_ok(text, NULL);
    mb_source_inputs in;
    memset(&in, 0, sizeof in);
    in.width = W;
    in.height = H;
    in.signals[MB_SIG_AO] = ao;
    in.signals[MB_SIG_CURVATURE] = curv;
    mb_error err = {{0}};
    assert_int_equal(mb_source_eval_plane(&e, &in, out, &err), MB_OK);
    for (int i = 0; i < W * H; ++i) {
        float expected = clamp01(want(ao[i], curv[i]));
        if (fabsf(out[i] - expected) > 2e-6f)
            print_error("%s at %d: %.9g, expected %.9g\n", text, i, (double)out[i], (double)expected);
        assert_true(fabsf(out[i] - expected) <= 2e-6f);
    }
    mb_source_free(&e);
}

static double f_ao(double a, double c) { (void)c; return a; }
static double f_invert(double a, double c) { (void)c; return 1 - a; }
static double f_remap(double a, double c) { (void)c; return (a - 0.25) / 0.5; }
static double f_remap_down(double a, double c) { (void)c; return (a - 0.8) / (0.2 - 0.8); }
static double f_smooth(double a, double c)
{
    (void)c;
    double t = (a - 0.2) / 0.6;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    return t * t * (3 - 2 * t);
}
static double f_gamma(double a, double c) { (void)c; return pow(a, 2.2); }
static double f_min(double a, double c) { return a < c ? a : c; }
static double f_max(double a, double c) { return a > c ? a : c; }
static double f_mul(double a, double c) { return a * (1 - c); }
static double f_nested(double a, double c)
{
    double m = a > 0.5 ? a : 0.5;
    return (1 - c) * m;
}

static void test_eval_planes(void **state)
{
    (void)state;
    expect_eval("ao", f_ao);
    expect_eval("invert(ao)", f_invert);
    expect_eval("ao:invert", f_invert);
    expect_eval("remap(ao, 0.25, 0.75)", f_remap);
    expect_eval("remap(ao, 0.8, 0.2)", f_remap_down);
    expect_eval("smoothstep(ao, 0.2, 0.8)", f_smooth);
    expect_eval("gamma(ao, 2.2)", f_gamma);
    expect_eval("min(ao, curvature)", f_min);
    expect_eval("max(curvature, ao)", f_max);
    expect_eval("mul(ao, invert(curvature))", f_mul);
    expect_eval("mul(invert(curvature), max(ao, 0.5))", f_nested);

    /* A signal the inputs lack is an error naming it, before anything is written. */
    mb_source_expr e = parse_ok("max(ao, cavity)", NULL);
    float ao[W * H] = {0}, out[W * H];
    mb_source_inputs in;
    memset(&in, 0, sizeof in);
    in.width = W;
    in.height = H;
    in.signals[MB_SIG_AO] = ao;
    mb_error err = {{0}};
    assert_int_equal(mb_source_eval_plane(&e, &in, out, &err), MB_ERR_USAGE);
    assert_non_null(strstr(err.message, "cavity"));
    mb_source_free(&e);

    /* Signal values outside [0, 1] (or NaN) come out clamped. */
    float wild[W * H];
    for (int i = 0; i < W * H; ++i)
        wild[i] = i % 3 == 0 ? -2.0f : i % 3 == 1 ? 3.0f : NAN;
    in.signals[MB_SIG_AO] = wild;
    e = parse_ok("ao", NULL);
    assert_int_equal(mb_source_eval_plane(&e, &in, out, &err), MB_OK);
    for (int i = 0; i < W * H; ++i)
        assert_true(out[i] == (i % 3 == 1 ? 1.0f : 0.0f));
    mb_source_free(&e);
}

static float img_value(int i, int c) { return (float)((i * 5 + c * 3) % 17) / 16.0f; }

static void write_exr(const char *name, int w, int h, int channels)
{
    mb_image im = {w, h, channels, malloc(sizeof(float) * (size_t)(w * h * channels))};
    assert_non_null(im.pixels);
    for (int i = 0; i < w * h; ++i)
        for (int c = 0; c < channels; ++c)
            im.pixels[i * channels + c] = img_value(i, c);
    mb_image_write_options wo = {MB_FORMAT_FLOAT, 1, 0, 0, 0};
    mb_error err = {{0}};
    assert_int_equal(mb_image_write(mb_test_path(name), &im, &wo, &err), MB_OK);
    free(im.pixels);
}

static void test_eval_images(void **state)
{
    (void)state;
    write_exr("rgb.exr", W, H, 3);
    write_exr("small.exr", 2, 2, 1);
    char text[1400];
    snprintf(text, sizeof text, "max(%s:g, mul(ao, '%s'))", mb_test_path("rgb.exr"), mb_test_path("rgb.exr"));
    mb_source_expr e = parse_ok(text, NULL);
    assert_int_equal(e.image_count, 2);
    const mb_source_expr *list[1] = {&e};
    mb_source_image_set set;
    mb_error err = {{0}};
    const mb_source_image_options io = {W, H, 0};
    assert_int_equal(mb_source_images_open(&set, list, 1, &io, &err), MB_OK);
    assert_int_equal(set.file_count, 1); /* one file, two planes (G and luminance) */
    assert_int_equal(set.plane_count, 2);
    assert_null(set.planes[0].plane);    /* headers only until decoded */
    assert_int_equal(mb_source_images_decode(&set, &err), MB_OK);

    float ao[W * H], out[W * H];
    for (int i = 0; i < W * H; ++i)
        ao[i] = ao_at(i);
    mb_source_inputs in;
    memset(&in, 0, sizeof in);
    in.width = W;
    in.height = H;
    in.signals[MB_SIG_AO] = ao;
    in.images = &set;
    assert_int_equal(mb_source_eval_plane(&e, &in, out, &err), MB_OK);
    for (int i = 0; i < W * H; ++i) {
        double g = img_value(i, 1);
        double lum = 0.2126 * img_value(i, 0) + 0.7152 * img_value(i, 1) + 0.0722 * img_value(i, 2);
        if (img_value(i, 0) == img_value(i, 1) && img_value(i, 1) == img_value(i, 2))
            lum = img_value(i, 0);
        double want = g > ao[i] * lum ? g : ao[i] * lum;
        assert_true(fabs(out[i] - want) < 1e-6);
    }
    /* Evaluated at another size than the set's: refused. */
    in.width = 2;
    in.height = 2;
    assert_int_equal(mb_source_eval_plane(&e, &in, out, &err), MB_ERR_INPUT);
    mb_source_images_free(&set);
    mb_source_free(&e);

    /* Another size: an input error naming both, unless resized. */
    snprintf(text, sizeof text, "mul(%s, %s:r)", mb_test_path("small.exr"), mb_test_path("rgb.exr"));
    e = parse_ok(text, NULL);
    list[0] = &e;
    assert_int_equal(mb_source_images_open(&set, list, 1, &io, &err), MB_ERR_INPUT);
    assert_non_null(strstr(err.message, "small.exr"));
    assert_non_null(strstr(err.message, "2 x 2"));
    const mb_source_image_options resize = {W, H, 1};
    assert_int_equal(mb_source_images_open(&set, list, 1, &resize, &err), MB_OK);
    assert_int_equal(mb_source_images_decode(&set, &err), MB_OK);
    assert_int_equal(set.files_resized, 1);
    in.width = W;
    in.height = H;
    assert_int_equal(mb_source_eval_plane(&e, &in, out, &err), MB_OK);
    for (int i = 0; i < W * H; ++i)
        assert_true(out[i] >= 0.0f && out[i] <= 1.0f);
    mb_source_images_free(&set);
    mb_source_free(&e);

    /* A missing file and a missing channel are input errors naming the file. */
    snprintf(text, sizeof text, "%s", mb_test_path("absent.png"));
    e = parse_ok(text, NULL);
    list[0] = &e;
    assert_int_equal(mb_source_images_open(&set, list, 1, &io, &err), MB_ERR_INPUT);
    assert_non_null(strstr(err.message, "absent.png"));
    mb_source_free(&e);
    snprintf(text, sizeof text, "%s:a", mb_test_path("rgb.exr"));
    e = parse_ok(text, NULL);
    list[0] = &e;
    assert_int_equal(mb_source_images_open(&set, list, 1, &io, &err), MB_ERR_INPUT);
    assert_non_null(strstr(err.message, "channel a"));
    mb_source_free(&e);
}

static void test_constructors(void **state)
{
    (void)state;
    mb_source_expr e, c;
    mb_error err = {{0}};
    float v;
    assert_int_equal(mb_source_from_constant(0.5f, &e, &err), MB_OK);
    assert_true(mb_source_is_constant(&e, &v) && v == 0.5f);
    assert_string_equal(e.text, "0.5");
    mb_source_free(&e);
    assert_int_equal(mb_source_from_constant(2.0f, &e, &err), MB_ERR_USAGE);
    assert_int_equal(mb_source_from_signal(MB_SIG_NORMAL_Y, &e, &err), MB_OK);
    assert_string_equal(e.text, "normal.y");
    assert_int_equal(e.signals, MB_SIGNAL_BIT(MB_SIG_NORMAL_Y));
    assert_int_equal(mb_source_invert(&e, &err), MB_OK);
    assert_string_equal(e.text, "invert(normal.y)");
    assert_int_equal(root(&e)->op, MB_SRC_INVERT);
    assert_int_equal(mb_source_copy(&e, &c, &err), MB_OK);
    mb_source_free(&e);
    assert_string_equal(c.text, "invert(normal.y)");
    assert_int_equal(c.node_count, 2);
    mb_source_free(&c);
    assert_int_equal(mb_source_from_image("n.png", 1, &e, &err), MB_OK);
    assert_string_equal(e.text, "n.png:g");
    assert_int_equal(e.images[0].channel, 1);
    assert_int_equal(mb_source_copy(&e, &c, &err), MB_OK);
    assert_string_equal(c.images[0].path, "n.png");
    mb_source_free(&e);
    mb_source_free(&c);
    assert_int_equal(mb_source_from_constant(0.25f, &e, &err), MB_OK);
    assert_int_equal(mb_source_invert(&e, &err), MB_OK);
    assert_true(mb_source_is_constant(&e, &v) && v == 0.75f);
    mb_source_free(&e);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_primaries),
        cmocka_unit_test(test_functions_and_folding),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_suggestions),
        cmocka_unit_test(test_eval_planes),
        cmocka_unit_test(test_eval_images),
        cmocka_unit_test(test_constructors),
    };
    return cmocka_run_group_tests(tests, group_setup, mb_test_scratch_teardown);
}
