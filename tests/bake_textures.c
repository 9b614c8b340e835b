/* bake_textures.c - the high poly's own textures as sources of material.roughness,
 * material.metallic, material.base-color.* and material.occlusion (glTF occlusionTexture's R as
 * 1 + strength (R - 1)), against exact answers.
 *
 * The scene: a flat square low poly over [0, 1]^2 (z = 0) whose UVs are its x, y, and a
 * coplanar high poly (a glTF or OBJ written here) whose texture UVs map the square onto the
 * whole texture, so bake texel (i, j) sees exactly the texture's UV square
 * [i/W, (i+1)/W) x [j/H, (j+1)/H). Textures are PNGs written with mb_image_write. Texels are
 * squares (the texture system's box reading), so the exact answer of a bake texel is the mean
 * of the texture texels under it:
 * - 1x (texture W x W): the texel itself; 4x (4W x 4W): the mean of its 4 x 4 block. With 256
 *   footprint positions each position's own footprint is 1/16 of a texel, smaller than a
 *   texture texel, so every lookup reads one texel; the 256 Sobol positions of a texel are a
 *   (0,8,2)-net, which puts exactly 16 of them in each of the 16 texture texels of the 4x case:
 *   the estimate is exact, and the tolerance is float rounding.
 * - a checker of texture texels 16 times finer than the bake's, read at one position a texel
 *   (no footprint): a point sample would give 0 or 1 (aliased); the filtered lookup gives the
 *   checker's mean 0.5 (its MIP levels above 0 are all 0.5).
 * - baseColorTexture is sRGB: code 128 decodes to 0.2158605; a fine black-and-white checker
 *   averages to 0.5 in linear light (0.214 if it were averaged before decoding). The
 *   desaturated colour (the detail map's R) is the Rec.709 luminance of the linear colour,
 *   sRGB-encoded: 0.7354 for linear grey 0.5.
 * - KHR_texture_transform (scale and offset) and a second UV set (texCoord 1) reproduce the
 *   plain case; an OBJ with map_Pr (v flipped on load), a GLB holding its image and a glTF
 *   holding it in a base64 data: URI too; a
 *   transform that leaves the texture meets the sampler's clamp in s and repeat in t. 1- and
 *   2-thread bakes are the same bits. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "gltf_synth.h"
#include "maskbake.h"
#include "test_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define W 16 /* the bake's size */
#define BIT MB_SIGNAL_BIT
#define EXACT 2e-6

/* Writes a size x size RGB PNG whose texel (x, y) is value(x, y, channel) (8-bit codes). */
static void write_png(const char *path, int size, int (*value)(int x, int y, int c))
{
    mb_image im = {size, size, 3, malloc((size_t)size * size * 3 * sizeof(float))};
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x)
            for (int c = 0; c < 3; ++c)
                im.pixels[((size_t)y * size + x) * 3 + c] = (float)value(x, y, c) / 255.0f;
    mb_image_write_options o = {.format = MB_FORMAT_U8, .no_dither = 1};
    mb_error err = {{0}};
    mb_test_check(mb_image_write(path, &im, &o, &err), &err);
    free(im.pixels);
}

/* G: a checker of texels; B: a gradient of codes over x and y; R: a constant. */
static int checker_gradient(int x, int y, int c)
{
    return c == 1 ? ((x + y) % 2) * 255 : c == 2 ? (x * 7 + y * 3) % 256 : 100;
}
static int fine_checker(int x, int y, int c) { (void)c; return ((x + y) % 2) * 255; }
static int grey_128(int x, int y, int c) { (void)x, (void)y, (void)c; return 128; }

/* How the high poly's glTF maps its texture. */
typedef struct gltf_case {
    const char *slot;       /* "baseColorTexture", "metallicRoughnessTexture", (the material's own)
                               "occlusionTexture", or "orm": metallicRoughness and occlusion on the
                               image (glTF's ORM packing) */
    const char *image;      /* file name beside the glTF */
    int texcoord;           /* the texture's set: its UVs map the square onto the texture */
    int transformed;        /* 1: the UVs are (x / 2 - 0.1, y / 2 + 0.2) and KHR_texture_transform undoes that;
                               2: the UVs are (x, y) and the transform maps them to 2 (x, y) - 0.5, which
                               leaves the texture on every side (the sampler clamps s, repeats t) */
    const char *factors;    /* the pbrMetallicRoughness factors, JSON members */
    int glb;                /* 1: a GLB holding the image (a PNG) in a bufferView; 2: a glTF holding it in a
                               base64 data: URI */
    const char *info;       /* more members of the textureInfo (", \"strength\": 0.5"), or NULL */
} gltf_case;

/* Writes the coplanar high poly as name.gltf (an embedded buffer; the image beside it), or as
 * name.glb with the image inside, and returns its path. */
static const char *write_high_gltf(const char *name, const gltf_case *g)
{
    float pos[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    float uv[2][8], plain[8] = {0, 0, 1, 0, 1, 1, 0, 1};
    for (int i = 0; i < 8; ++i) {
        const float t = g->transformed == 1 ? plain[i] / 2 + (i % 2 ? 0.2f : -0.1f) : plain[i];
        uv[g->texcoord][i] = t;
        uv[1 - g->texcoord][i] = 0.3f; /* the other set leads nowhere */
    }
    const uint16_t idx[6] = {0, 1, 2, 0, 2, 3};
    static blob buf; /* 64 KiB: kept off the stack */
    buf.size = 0;
    blob_add(&buf, pos, 48), blob_add(&buf, uv[0], 32), blob_add(&buf, uv[1], 32), blob_add(&buf, idx, 12);
    static char image[1 << 17], json[1 << 18]; /* a data URI's image: kept off the stack */
    char buffers[128], png_view[96] = "";
    snprintf(image, sizeof image, "\"uri\": \"%s\"", g->image);
    if (g->glb == 2) {
        size_t png_size;
        unsigned char *png = mb_test_read_file(mb_test_path(g->image), &png_size);
        char *text = base64(png, png_size);
        assert_true(strlen(text) + 64 < sizeof image);
        snprintf(image, sizeof image, "\"uri\": \"data:image/png;base64,%s\"", text);
        free(text);
        free(png);
    }
    snprintf(buffers, sizeof buffers, "%s", DATA_URI_TAIL); /* write_gltf fills it */
    if (g->glb == 1) {
        size_t png_size;
        unsigned char *png = mb_test_read_file(mb_test_path(g->image), &png_size);
        const size_t at = blob_add(&buf, png, png_size);
        free(png);
        snprintf(png_view, sizeof png_view, ", {\"buffer\": 0, \"byteOffset\": %zu, \"byteLength\": %zu}", at, png_size);
        snprintf(image, sizeof image, "\"bufferView\": 2, \"mimeType\": \"image/png\"");
        snprintf(buffers, sizeof buffers, "\"buffers\": [{\"byteLength\": %zu}]", buf.size);
    }
    char transform[160] = "", material[512];
    if (g->transformed)
        snprintf(transform, sizeof transform, ", \"extensions\": {\"KHR_texture_transform\": {\"offset\": %s, \"scale\": [2, 2]}}",
                 g->transformed == 1 ? "[0.2, -0.4]" : "[-0.5, -0.5]");
    const int own = !strcmp(g->slot, "occlusionTexture"); /* a member of the material, not of pbrMetallicRoughness */
    const int orm = !strcmp(g->slot, "orm");              /* metallicRoughness and occlusion on one image */
    char also[256] = "";
    snprintf(material, sizeof material, "\"%s\": {\"index\": 0, \"texCoord\": %d%s%s}",
             orm ? "metallicRoughnessTexture" : g->slot, g->texcoord, g->info ? g->info : "", transform);
    if (orm)
        snprintf(also, sizeof also, ", \"occlusionTexture\": {\"index\": 0, \"texCoord\": %d%s}", g->texcoord, transform);
    snprintf(json, sizeof json,
             "{\"asset\": {\"version\": \"2.0\"}, \"extensionsUsed\": [\"KHR_texture_transform\"],"
             " \"scenes\": [{\"nodes\": [0]}], \"nodes\": [{\"mesh\": 0}],"
             " \"meshes\": [{\"primitives\": [{\"attributes\": {\"POSITION\": 0, \"TEXCOORD_0\": 1, \"TEXCOORD_1\": 2},"
             " \"indices\": 3, \"material\": 0}]}],"
             " \"materials\": [{\"name\": \"scan\", \"pbrMetallicRoughness\": {%s %s}%s%s}],"
             " \"textures\": [{\"source\": 0, \"sampler\": 0}], \"samplers\": [{\"wrapS\": 33071, \"wrapT\": 10497}],"
             " \"images\": [{%s}], %s,"
             " \"bufferViews\": [{\"buffer\": 0, \"byteOffset\": 0, \"byteLength\": 112},"
             " {\"buffer\": 0, \"byteOffset\": 112, \"byteLength\": 12}%s],"
             " \"accessors\": [{\"bufferView\": 0, \"byteOffset\": 0, \"componentType\": 5126, \"count\": 4, \"type\": \"VEC3\","
             " \"min\": [0, 0, 0], \"max\": [1, 1, 0]},"
             " {\"bufferView\": 0, \"byteOffset\": 48, \"componentType\": 5126, \"count\": 4, \"type\": \"VEC2\"},"
             " {\"bufferView\": 0, \"byteOffset\": 80, \"componentType\": 5126, \"count\": 4, \"type\": \"VEC2\"},"
             " {\"bufferView\": 1, \"componentType\": 5123, \"count\": 6, \"type\": \"SCALAR\"}]}",
             g->factors ? g->factors : (own ? "\"roughnessFactor\": 1" : ""), own ? "" : material, own ? ", " : "",
             own ? material : also, image, buffers, png_view);
    char file[128];
    snprintf(file, sizeof file, "%s.%s", name, g->glb == 1 ? "glb" : "gltf");
    return g->glb == 1 ? write_glb(file, json, &buf) : write_gltf(file, json, &buf);
}

/* The low poly (mb_test_unit_square) and high_path loaded as a bake loads a high poly whose textures are
 * read. */
static void load_pair(const char *high_path, mb_mesh *low, mb_mesh *high)
{
    mb_test_unit_square(low, 0);
    mb_error err = {{0}};
    mb_load_options lo = {.flat_shading = 1, .skip_uvs = 1, .texture_uvs = 1};
    mb_test_check(mb_mesh_load(high_path, &lo, high, &err), &err);
}

/* Bakes the material signals of high_path at W x W with `footprint` positions a texel (0: one
 * projection position) on `threads`. */
static void bake(const char *high_path, int footprint, int threads, mb_bake_result *out)
{
    mb_mesh low, high;
    load_pair(high_path, &low, &high);
    mb_error err = {{0}};
    mb_bake_options o = mb_test_bake_options(W, 1);
    o.threads = threads;
    o.footprint_samples = footprint;
    o.signals_given = 1;
    o.signals = BIT(MB_SIG_MATERIAL_METALLIC) | BIT(MB_SIG_MATERIAL_ROUGHNESS) | BIT(MB_SIG_MATERIAL_BASE_COLOR_R) |
                BIT(MB_SIG_MATERIAL_BASE_COLOR_G) | BIT(MB_SIG_MATERIAL_BASE_COLOR_B) |
                BIT(MB_SIG_MATERIAL_BASE_COLOR_DESATURATED) | BIT(MB_SIG_MATERIAL_OCCLUSION);
    mb_test_check(mb_bake(&low, &high, &o, out, &err), &err);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* The exact mean of the texture texels under bake texel (x, y) of a (W * density)^2 texture. */
static double texel_mean(int (*value)(int, int, int), int channel, int density, int x, int y)
{
    double sum = 0;
    for (int j = 0; j < density; ++j)
        for (int i = 0; i < density; ++i)
            sum += value(x * density + i, y * density + j, channel) / 255.0;
    return sum / (density * density);
}

/* Checks roughness (G) and metallic (B) of every texel against the exact box means. */
static void check_metallic_roughness(const mb_bake_result *r, int density)
{
    double worst = 0;
    for (int y = 0; y < W; ++y)
        for (int x = 0; x < W; ++x) {
            const size_t t = (size_t)y * W + x;
            const double er = texel_mean(checker_gradient, 1, density, x, y);
            const double em = texel_mean(checker_gradient, 2, density, x, y);
            worst = fmax(worst, fabs(r->signals[MB_SIG_MATERIAL_ROUGHNESS][t] - er));
            worst = fmax(worst, fabs(r->signals[MB_SIG_MATERIAL_METALLIC][t] - em));
        }
    printf("# density %dx: largest error %.3g\n", density, worst);
    assert_true(worst <= EXACT);
}

static void test_exact_1x_and_4x(void **state)
{
    (void)state;
    const int densities[2] = {1, 4};
    for (int k = 0; k < 2; ++k) {
        char png[64], name[64];
        snprintf(png, sizeof png, "mr%d.png", densities[k]);
        snprintf(name, sizeof name, "plain%d", densities[k]);
        write_png(mb_test_path(png), W * densities[k], checker_gradient);
        gltf_case g = {"metallicRoughnessTexture", png, 0, 0, NULL, 0, NULL};
        mb_bake_result r;
        bake(write_high_gltf(name, &g), 256, 2, &r);
        check_metallic_roughness(&r, densities[k]);
        mb_bake_result_free(&r);
    }
}

static void test_transform_and_second_set(void **state)
{
    (void)state;
    write_png(mb_test_path("mr4.png"), W * 4, checker_gradient);
    const gltf_case cases[2] = {{"metallicRoughnessTexture", "mr4.png", 0, 1, NULL, 0, NULL},
                                {"metallicRoughnessTexture", "mr4.png", 1, 0, NULL, 0, NULL}};
    for (int k = 0; k < 2; ++k) {
        mb_bake_result r;
        bake(write_high_gltf(k ? "set1" : "transformed", &cases[k]), 256, 2, &r);
        check_metallic_roughness(&r, 4);
        mb_bake_result_free(&r);
    }
}

/* The sampler's wrap modes: with the transform of case 2 bake texel (x, y) reads texture texels
 * 2x - 8 and 2x - 7 (clamped to the texture) by 2y - 8 and 2y - 7 (modulo its size) of a
 * W x W texture, a quarter of the texel each: 64 of its 256 net positions each. */
static void test_wrap_modes(void **state)
{
    (void)state;
    write_png(mb_test_path("wrap.png"), W, checker_gradient);
    gltf_case g = {"metallicRoughnessTexture", "wrap.png", 0, 2, NULL, 0, NULL};
    mb_bake_result r;
    bake(write_high_gltf("wrap", &g), 256, 2, &r);
    double worst = 0;
    for (int y = 0; y < W; ++y)
        for (int x = 0; x < W; ++x) {
            double sum = 0;
            for (int j = 0; j < 2; ++j)
                for (int i = 0; i < 2; ++i) {
                    const int s = 2 * x - 8 + i, t = 2 * y - 8 + j;
                    sum += checker_gradient(s < 0 ? 0 : s >= W ? W - 1 : s, (t + W) % W, 2) / 255.0;
                }
            worst = fmax(worst, fabs(r.signals[MB_SIG_MATERIAL_METALLIC][(size_t)y * W + x] - sum / 4));
        }
    printf("# wrap modes: largest error %.3g\n", worst);
    assert_true(worst <= EXACT);
    mb_bake_result_free(&r);
}

/* filtered-smoothness's base is 1 - the roughness at each hit, its texture included: on the flat
 * high poly (no spread) at 1x, 1 - the texel's roughness. */
static void test_filtered_smoothness_base(void **state)
{
    (void)state;
    write_png(mb_test_path("base.png"), W, checker_gradient);
    gltf_case g = {"metallicRoughnessTexture", "base.png", 0, 0, NULL, 0, NULL};
    mb_mesh low, high;
    load_pair(write_high_gltf("base", &g), &low, &high);
    mb_bake_options o = mb_test_bake_options(W, 1);
    o.footprint_samples = 256;
    o.signals_given = 1;
    o.signals = BIT(MB_SIG_FILTERED_SMOOTHNESS);
    mb_bake_result r;
    mb_error err = {{0}};
    mb_test_check(mb_bake(&low, &high, &o, &r, &err), &err);
    for (int y = 0; y < W; ++y)
        for (int x = 0; x < W; ++x)
            assert_true(fabs(r.signals[MB_SIG_FILTERED_SMOOTHNESS][(size_t)y * W + x] -
                             (1.0 - checker_gradient(x, y, 1) / 255.0)) <= EXACT);
    mb_bake_result_free(&r);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* The image inside the mesh file: a GLB's bufferView (kind 1), a glTF's base64 data: URI (2). */
static void test_embedded_images(void **state)
{
    (void)state;
    for (int kind = 1; kind <= 2; ++kind) {
        write_png(mb_test_path("embedded_mr.png"), W * 4, checker_gradient);
        gltf_case g = {"metallicRoughnessTexture", "embedded_mr.png", 0, 0, NULL, kind, NULL};
        const char *high = write_high_gltf(kind == 1 ? "embedded" : "data_uri", &g);
        remove(mb_test_path("embedded_mr.png")); /* the mesh file's own copy is what is read */
        mb_bake_result r;
        bake(high, 256, 2, &r);
        check_metallic_roughness(&r, 4);
        mb_bake_result_free(&r);
    }
}

static void test_obj_maps(void **state)
{
    (void)state;
    write_png(mb_test_path("obj_mr.png"), W, checker_gradient);
    mb_test_write_text(mb_test_path("high.mtl"), "newmtl scan\nPm 1\nmap_Pr -imfchan g obj_mr.png\nmap_Pm -imfchan b obj_mr.png\n");
    /* OBJ's v runs up: vt (x, 1 - y) is the glTF UV (x, y) the other cases use. */
    const char *obj = mb_test_write_text(mb_test_path("high.obj"), "mtllib high.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                                                   "vt 0 1\nvt 1 1\nvt 1 0\nvt 0 0\nusemtl scan\n"
                                                                   "f 1/1 2/2 3/3\nf 1/1 3/3 4/4\n");
    mb_bake_result r;
    bake(obj, 256, 2, &r);
    check_metallic_roughness(&r, 1);
    mb_bake_result_free(&r);
}

static void test_fine_texture_is_filtered(void **state)
{
    (void)state;
    write_png(mb_test_path("fine.png"), W * 16, fine_checker);
    gltf_case g = {"metallicRoughnessTexture", "fine.png", 0, 0, NULL, 0, NULL};
    const char *high = write_high_gltf("fine", &g);
    const int footprints[2] = {0, 32};
    for (int k = 0; k < 2; ++k) {
        mb_bake_result r;
        bake(high, footprints[k], 2, &r);
        double worst = 0;
        for (size_t t = 0; t < (size_t)W * W; ++t)
            worst = fmax(worst, fabs(r.signals[MB_SIG_MATERIAL_ROUGHNESS][t] - 0.5));
        printf("# fine checker, footprint %d: largest distance from 0.5 %.3g\n", footprints[k], worst);
        assert_true(worst <= 0.02);
        mb_bake_result_free(&r);
    }
}

static void test_base_color_srgb(void **state)
{
    (void)state;
    write_png(mb_test_path("grey.png"), W, grey_128);
    write_png(mb_test_path("fine_colour.png"), W * 16, fine_checker);
    const double grey = pow((128 / 255.0 + 0.055) / 1.055, 2.4);
    /* the desaturated colour of (0.5 grey, grey, grey): its Rec.709 luminance, sRGB-encoded */
    const double luminance = (0.2126 * 0.5 + 0.7152 + 0.0722) * grey;
    const double desaturated = 1.055 * pow(luminance, 1 / 2.4) - 0.055;
    const gltf_case cases[2] = {
        {"baseColorTexture", "grey.png", 0, 0, "\"baseColorFactor\": [0.5, 1, 1, 1], \"roughnessFactor\": 0.25,", 0, NULL},
        {"baseColorTexture", "fine_colour.png", 0, 0, NULL, 0, NULL}};
    for (int k = 0; k < 2; ++k) {
        mb_bake_result r;
        bake(write_high_gltf(k ? "fine_colour" : "grey", &cases[k]), k ? 0 : 32, 2, &r);
        for (size_t t = 0; t < (size_t)W * W; ++t) {
            if (!k) {
                assert_true(fabs(r.signals[MB_SIG_MATERIAL_BASE_COLOR_R][t] - 0.5 * grey) <= EXACT);
                assert_true(fabs(r.signals[MB_SIG_MATERIAL_BASE_COLOR_G][t] - grey) <= EXACT);
                assert_true(fabs(r.signals[MB_SIG_MATERIAL_ROUGHNESS][t] - 0.25) <= EXACT); /* no texture: factor */
                assert_true(fabs(r.signals[MB_SIG_MATERIAL_BASE_COLOR_DESATURATED][t] - desaturated) <= EXACT);
            } else {
                assert_true(fabs(r.signals[MB_SIG_MATERIAL_BASE_COLOR_B][t] - 0.5) <= 0.02);
                /* a fine black-and-white checker: linear grey 0.5 everywhere, sRGB-encoded */
                assert_true(fabs(r.signals[MB_SIG_MATERIAL_BASE_COLOR_DESATURATED][t] - 0.7354) <= 0.01);
            }
        }
        mb_bake_result_free(&r);
    }
}

static void test_threads_same_bits(void **state)
{
    (void)state;
    write_png(mb_test_path("fine_t.png"), W * 16, fine_checker);
    write_png(mb_test_path("mr_t.png"), W * 4, checker_gradient);
    const gltf_case cases[3] = {{"baseColorTexture", "fine_t.png", 0, 0, NULL, 0, NULL},
                                {"metallicRoughnessTexture", "mr_t.png", 0, 1, NULL, 0, NULL},
                                {"occlusionTexture", "fine_t.png", 0, 1, NULL, 0, ", \"strength\": 0.5"}};
    const char *names[3] = {"threads_colour", "threads_mr", "threads_occlusion"};
    for (int k = 0; k < 3; ++k) {
        const char *high = write_high_gltf(names[k], &cases[k]);
        mb_bake_result one, two;
        bake(high, 32, 1, &one);
        bake(high, 32, 2, &two);
        mb_test_same_planes(&one, &two);
        mb_bake_result_free(&one);
        mb_bake_result_free(&two);
    }
}

static void test_missing_texture(void **state)
{
    (void)state;
    gltf_case g = {"baseColorTexture", "nowhere.png", 0, 0, NULL, 0, NULL};
    const char *high = write_high_gltf("missing", &g);
    mb_mesh low, m;
    load_pair(high, &low, &m);
    mb_error err = {{0}};
    mb_bake_options o = mb_test_bake_options(W, 1);
    o.signals_given = 1;
    o.signals = BIT(MB_SIG_MATERIAL_BASE_COLOR_R);
    mb_bake_result r;
    assert_int_equal(mb_bake(&low, &m, &o, &r, &err), MB_ERR_INPUT);
    printf("# %s\n", err.message);
    assert_non_null(strstr(err.message, "nowhere.png"));
    assert_non_null(strstr(err.message, "scan"));
    mb_mesh_free(&low);
    mb_mesh_free(&m);
}

/* R: a checker of a gradient's codes and white, what the occlusion reads; G, B: constants. */
static int occlusion_codes(int x, int y, int c)
{
    return c ? 40 : (x + y) % 2 ? (x * 7 + y * 3) % 256 : 255;
}

/* Checks material.occlusion of every texel against 1 + strength (the exact box mean of R - 1). */
static void check_occlusion(const mb_bake_result *r, int density, double strength)
{
    double worst = 0;
    for (int y = 0; y < W; ++y)
        for (int x = 0; x < W; ++x) {
            const double e = 1.0 + strength * (texel_mean(occlusion_codes, 0, density, x, y) - 1.0);
            worst = fmax(worst, fabs(r->signals[MB_SIG_MATERIAL_OCCLUSION][(size_t)y * W + x] - e));
        }
    printf("# occlusion, density %dx, strength %g: largest error %.3g\n", density, strength, worst);
    assert_true(worst <= EXACT);
}

/* glTF occlusionTexture: R, 1 + strength (R - 1), the exact box means at 1x and 4x (strength 1
 * by default), strength 0 bakes 1 and 0.5 half the occlusion; on a second UV set through
 * KHR_texture_transform the same; the other material signals are their factors (the occlusion
 * texture is read by material.occlusion alone). (1 and 2 threads: test_threads_same_bits.) */
static void test_occlusion_texture(void **state)
{
    (void)state;
    write_png(mb_test_path("ao1.png"), W, occlusion_codes);
    write_png(mb_test_path("ao4.png"), W * 4, occlusion_codes);
    const struct {
        gltf_case g;
        int density;
        double strength;
    } cases[] = {
        {{"occlusionTexture", "ao1.png", 0, 0, NULL, 0, NULL}, 1, 1.0},
        {{"occlusionTexture", "ao4.png", 0, 0, NULL, 0, NULL}, 4, 1.0},
        {{"occlusionTexture", "ao4.png", 0, 0, NULL, 0, ", \"strength\": 0"}, 4, 0.0},
        {{"occlusionTexture", "ao4.png", 0, 0, NULL, 0, ", \"strength\": 0.5"}, 4, 0.5},
        {{"occlusionTexture", "ao4.png", 1, 1, NULL, 0, ", \"strength\": 0.5"}, 4, 0.5},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; ++k) {
        char name[32];
        snprintf(name, sizeof name, "occlusion%zu", k);
        const char *high = write_high_gltf(name, &cases[k].g);
        mb_bake_result r;
        bake(high, 256, 2, &r);
        check_occlusion(&r, cases[k].density, cases[k].strength);
        for (size_t t = 0; t < (size_t)W * W; ++t)
            assert_true(r.signals[MB_SIG_MATERIAL_ROUGHNESS][t] == 1.0f && r.signals[MB_SIG_MATERIAL_BASE_COLOR_G][t] == 1.0f);
        mb_bake_result_free(&r);
    }
}

/* glTF's ORM packing, one image for occlusion (R), roughness (G) and metallic (B): each exact. */
static int orm_codes(int x, int y, int c)
{
    return c ? checker_gradient(x, y, c) : occlusion_codes(x, y, 0);
}

static void test_orm_image(void **state)
{
    (void)state;
    write_png(mb_test_path("orm4.png"), W * 4, orm_codes);
    gltf_case g = {"orm", "orm4.png", 0, 0, NULL, 0, NULL};
    char path[512];
    snprintf(path, sizeof path, "%s", write_high_gltf("orm", &g));
    mb_mesh low, high;
    load_pair(path, &low, &high);
    assert_int_equal(high.texture_file_count, 1); /* one image, read for all three */
    mb_mesh_free(&low);
    mb_mesh_free(&high);
    mb_bake_result r;
    bake(path, 256, 2, &r);
    check_metallic_roughness(&r, 4);
    check_occlusion(&r, 4, 1.0); /* R is occlusion_codes' */
    mb_bake_result_free(&r);
}

/* A strength outside [0, 1] (glTF's range) is an input error naming the file and the material. */
static void test_occlusion_strength_range(void **state)
{
    (void)state;
    write_png(mb_test_path("ao_range.png"), W, occlusion_codes);
    gltf_case g = {"occlusionTexture", "ao_range.png", 0, 0, NULL, 0, ", \"strength\": 1.5"};
    const char *high = write_high_gltf("occlusion_range", &g);
    mb_mesh m;
    mb_error err = {{0}};
    mb_load_options lo = {.texture_uvs = 1};
    assert_int_equal(mb_mesh_load(high, &lo, &m, &err), MB_ERR_INPUT);
    printf("# %s\n", err.message);
    assert_non_null(strstr(err.message, "occlusion_range.gltf"));
    assert_non_null(strstr(err.message, "occlusionTexture strength"));
}

static int setup(void **state)
{
    (void)state;
    return mb_test_scratch_dir("bake_textures") ? 0 : -1;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_exact_1x_and_4x),        cmocka_unit_test(test_transform_and_second_set),
        cmocka_unit_test(test_obj_maps),               cmocka_unit_test(test_embedded_images),
        cmocka_unit_test(test_wrap_modes),             cmocka_unit_test(test_filtered_smoothness_base),               cmocka_unit_test(test_fine_texture_is_filtered),
        cmocka_unit_test(test_base_color_srgb),        cmocka_unit_test(test_threads_same_bits),
        cmocka_unit_test(test_missing_texture),        cmocka_unit_test(test_occlusion_texture),
        cmocka_unit_test(test_occlusion_strength_range), cmocka_unit_test(test_orm_image),
    };
    return cmocka_run_group_tests(tests, setup, mb_test_scratch_teardown);
}
