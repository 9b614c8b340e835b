/* bake_normal_map.c - the high poly's normal map perturbs the shading normal that the normal map,
 * the object-space normal and normal variance (filtered smoothness) read, against exact answers;
 * AO, the bent normal and thickness trace the geometry around the unperturbed normal.
 *
 * The scene: a flat high poly, the unit square at z = 0 (a glTF, or an OBJ with `norm`, written
 * here) carrying a tangent-space normal map on its texture UVs, under a flat low poly, the same
 * square at z = 0.02 with UVs (x, y).
 * - A constant tilt m: the high poly's texture UVs are its (y, 1 - x), a quarter turn from the
 *   low poly's, so its MikkTSpace frame is tangent +y, bitangent +x (glTF's v grows down, the
 *   bitangent points up the image) while the low poly's is tangent +x, bitangent -y: the bake
 *   must give (m.y, -m.x, m.z), normalised. Scale 0 gives the flat (0, 0, 1); scale 2 doubles
 *   m.x and m.y before normalising, as glTF says.
 * - Fine bumps: normals of h = A sin(kx) sin(ky) with slope amplitude A k = 0.8 at four periods
 *   a bake texel (a 16-bit map, 32 x 32 of its texels a bake texel). The exact answer is the
 *   length l of the mean of the map's unit texel normals under the texel, through the pass's
 *   vMF rule; the bake must come within a tolerance of it, where without the map it gives the
 *   base smoothness.
 * - 1 and 2 threads give the same bits. */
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

#define W 8              /* the bake's size */
#define MAP (W * 32)     /* the bumps' map size */
#define PERIOD 8         /* map texels a bump period: four a bake texel */
#define SLOPE 0.8        /* A k */
#define BIT MB_SIGNAL_BIT

static const double tilt[3] = {0.3, -0.2, 1.0}; /* the constant map's vector before normalising */

/* The bumps' unit normal at map texel (x, y) (its centre). */
static void bump_normal(int x, int y, double n[3])
{
    const double k = 2 * 3.14159265358979323846 / PERIOD, a = SLOPE / k, px = (x + 0.5) * k, py = (y + 0.5) * k;
    /* h = a sin(px) sin(py): n = normalize(-dh/dx, -dh/dy, 1) in tangent space (x right, y up the image) */
    const double hx = a * k * cos(px) * sin(py), hy = a * k * sin(px) * cos(py);
    n[0] = -hx, n[1] = hy, n[2] = 1; /* image y grows down, tangent-space y up */
    const double l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int c = 0; c < 3; ++c)
        n[c] /= l;
}

/* Writes a size x size 16-bit RGB normal map whose texel (x, y) encodes normal(x, y) * 0.5 + 0.5. */
static void write_map(const char *path, int size, void (*normal)(int x, int y, double n[3]))
{
    mb_image im = {size, size, 3, malloc((size_t)size * size * 3 * sizeof(float))};
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            double n[3];
            normal(x, y, n);
            for (int c = 0; c < 3; ++c)
                im.pixels[((size_t)y * size + x) * 3 + c] = (float)(n[c] * 0.5 + 0.5);
        }
    mb_image_write_options o = {.format = MB_FORMAT_U16, .no_dither = 1};
    mb_error err = {{0}};
    mb_test_check(mb_image_write(path, &im, &o, &err), &err);
    free(im.pixels);
}

static void tilt_normal(int x, int y, double n[3])
{
    (void)x, (void)y;
    const double l = sqrt(tilt[0] * tilt[0] + tilt[1] * tilt[1] + tilt[2] * tilt[2]);
    for (int c = 0; c < 3; ++c)
        n[c] = tilt[c] / l;
}

/* The vector map texel (x, y) of write_map decodes to: its 16-bit codes, 2 c - 1, normalised. */
static void decoded(void (*normal)(int, int, double[3]), int x, int y, double n[3])
{
    double v[3], l = 0;
    normal(x, y, v);
    for (int c = 0; c < 3; ++c) {
        n[c] = 2.0 * (round((v[c] * 0.5 + 0.5) * 65535.0) / 65535.0) - 1.0;
        l += n[c] * n[c];
    }
    for (int c = 0; c < 3; ++c)
        n[c] /= sqrt(l);
}

/* Writes the high poly as name.gltf with a normalTexture (scale) on image, its texture UVs
 * (y, 1 - x) when turned, else (x, y); returns its path. */
static const char *write_high(const char *name, const char *image, double scale, int turned)
{
    const float pos[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    float uv[8];
    for (int i = 0; i < 4; ++i) {
        uv[2 * i] = turned ? pos[3 * i + 1] : pos[3 * i];
        uv[2 * i + 1] = turned ? 1 - pos[3 * i] : pos[3 * i + 1];
    }
    const uint16_t idx[6] = {0, 1, 2, 0, 2, 3};
    static blob buf;
    buf.size = 0;
    blob_add(&buf, pos, 48), blob_add(&buf, uv, 32), blob_add(&buf, idx, 12);
    char json[3072];
    snprintf(json, sizeof json,
             "{\"asset\": {\"version\": \"2.0\"}, \"scenes\": [{\"nodes\": [0]}], \"nodes\": [{\"mesh\": 0}],"
             " \"meshes\": [{\"primitives\": [{\"attributes\": {\"POSITION\": 0, \"TEXCOORD_0\": 1},"
             " \"indices\": 2, \"material\": 0}]}],"
             " \"materials\": [{\"name\": \"bumpy\", \"normalTexture\": {\"index\": 0, \"scale\": %g}}],"
             " \"textures\": [{\"source\": 0}], \"images\": [{\"uri\": \"%s\"}], " DATA_URI_BUFFER ","
             " \"bufferViews\": [{\"buffer\": 0, \"byteOffset\": 0, \"byteLength\": 80},"
             " {\"buffer\": 0, \"byteOffset\": 80, \"byteLength\": 12}],"
             " \"accessors\": [{\"bufferView\": 0, \"byteOffset\": 0, \"componentType\": 5126, \"count\": 4, \"type\": \"VEC3\","
             " \"min\": [0, 0, 0], \"max\": [1, 1, 0]},"
             " {\"bufferView\": 0, \"byteOffset\": 48, \"componentType\": 5126, \"count\": 4, \"type\": \"VEC2\"},"
             " {\"bufferView\": 1, \"componentType\": 5123, \"count\": 6, \"type\": \"SCALAR\"}]}",
             scale, image);
    char file[96];
    snprintf(file, sizeof file, "%s.gltf", name);
    return write_gltf(file, json, &buf);
}

/* Bakes `signals` of high_path (loaded as a bake loads a high poly whose textures it reads; its
 * normal maps dropped when without_maps) on `threads`, base smoothness 0.5. */
static void bake_maps(const char *high_path, mb_signal_set signals, int threads, int without_maps, mb_bake_result *out)
{
    mb_mesh low, high;
    mb_test_unit_square(&low, 0.02);
    mb_error err = {{0}};
    mb_load_options lo = {.flat_shading = 1, .skip_uvs = 1, .texture_uvs = 1};
    mb_test_check(mb_mesh_load(high_path, &lo, &high, &err), &err);
    for (size_t i = 0; without_maps && i < high.material_count; ++i)
        high.materials[i].normal_texture.file = 0;
    mb_bake_options o = mb_test_bake_options(W, 1);
    o.threads = threads;
    o.signals_given = 1;
    o.signals = signals;
    o.has_base_smoothness = 1;
    o.base_smoothness = 0.5f;
    mb_test_check(mb_bake(&low, &high, &o, out, &err), &err);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

static void bake(const char *high_path, mb_signal_set signals, int threads, mb_bake_result *out)
{
    bake_maps(high_path, signals, threads, 0, out);
}

#define NORMAL_SIGNALS (BIT(MB_SIG_NORMAL_X) | BIT(MB_SIG_NORMAL_Y) | BIT(MB_SIG_NORMAL_Z))

#define OBJECT_NORMAL_SIGNALS (BIT(MB_SIG_OBJECT_NORMAL_X) | BIT(MB_SIG_OBJECT_NORMAL_Y) | BIT(MB_SIG_OBJECT_NORMAL_Z))

/* The largest distance of any texel's baked vector (decoded) from the unit vector along e: the
 * planes of signals x, x + 1, x + 2 (normal.x or object-normal.x). */
static double vector_error(const mb_bake_result *r, mb_signal x, const double e[3])
{
    const double l = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    double worst = 0;
    for (size_t t = 0; t < (size_t)W * W; ++t)
        for (int c = 0; c < 3; ++c)
            worst = fmax(worst, fabs((r->signals[x + c][t] * 2.0 - 1.0) - e[c] / l));
    return worst;
}

static double normal_error(const mb_bake_result *r, const double e[3])
{
    return vector_error(r, MB_SIG_NORMAL_X, e);
}

/* The tilt in the tangent-space normal, and in the object-space normal, which reads the
 * perturbed normal too: the high poly's frame is tangent +y, bitangent +x, so the map's m is the
 * world vector (s m.y, s m.x, m.z), normalised, at scale s. 1 and 2 threads the same bits. */
static void test_constant_tilt(void **state)
{
    (void)state;
    write_map(mb_test_path("tilt.png"), 16, tilt_normal);
    double m[3];
    decoded(tilt_normal, 0, 0, m);
    const double scales[3] = {1, 0, 2};
    for (int k = 0; k < 3; ++k) {
        char name[32];
        snprintf(name, sizeof name, "tilt%d", k);
        const char *high = write_high(name, "tilt.png", scales[k], 1);
        mb_bake_result r;
        bake(high, NORMAL_SIGNALS | OBJECT_NORMAL_SIGNALS, 2, &r);
        const double s = scales[k], expect[3] = {s * m[1], -s * m[0], m[2]}, world[3] = {s * m[1], s * m[0], m[2]};
        const double err = normal_error(&r, expect), object_err = vector_error(&r, MB_SIG_OBJECT_NORMAL_X, world);
        printf("# constant tilt, scale %g: largest error %.3g, object space %.3g\n", s, err, object_err);
        assert_true(err <= 1e-4);
        assert_true(object_err <= 1e-4);
        if (!k) {
            mb_bake_result one;
            bake(high, NORMAL_SIGNALS | OBJECT_NORMAL_SIGNALS, 1, &one);
            mb_test_same_planes(&one, &r);
            mb_bake_result_free(&one);
        }
        mb_bake_result_free(&r);
    }
}

/* AO, the bent normal and thickness trace the geometry from its positions around the normal the
 * mesh interpolates, not around the normal map's (a tilted hemisphere would send rays into the
 * flat surface itself): with the tilt map they are the bits of the same high poly without it. */
static void test_ao_reads_geometry(void **state)
{
    (void)state;
    write_map(mb_test_path("ao_tilt.png"), 16, tilt_normal);
    const char *high = write_high("ao_tilt", "ao_tilt.png", 1, 1);
    const mb_signal_set signals = BIT(MB_SIG_AO) | BIT(MB_SIG_BENT_NORMAL_X) | BIT(MB_SIG_BENT_NORMAL_Y) |
                                  BIT(MB_SIG_BENT_NORMAL_Z) | BIT(MB_SIG_THICKNESS);
    mb_bake_result with, without;
    bake_maps(high, signals, 2, 0, &with);
    bake_maps(high, signals, 2, 1, &without);
    mb_test_same_planes(&with, &without);
    for (size_t t = 0; t < (size_t)W * W; ++t)
        assert_true(with.signals[MB_SIG_AO][t] == 1.0f); /* the open plane */
    mb_bake_result_free(&with);
    mb_bake_result_free(&without);
}

static void test_obj_norm(void **state)
{
    (void)state;
    write_map(mb_test_path("obj_tilt.png"), 16, tilt_normal);
    mb_test_write_text(mb_test_path("tilt.mtl"), "newmtl bumpy\nnorm -bm 1 obj_tilt.png\n");
    /* OBJ's v runs up: vt (x, 1 - y) is the glTF UV (x, y), so the frames are the low poly's. */
    const char *obj = mb_test_write_text(mb_test_path("tilt.obj"), "mtllib tilt.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                                                  "vt 0 1\nvt 1 1\nvt 1 0\nvt 0 0\nusemtl bumpy\n"
                                                                  "f 1/1 2/2 3/3\nf 1/1 3/3 4/4\n");
    double m[3];
    decoded(tilt_normal, 0, 0, m);
    mb_bake_result r;
    bake(obj, NORMAL_SIGNALS, 2, &r);
    const double err = normal_error(&r, m);
    printf("# OBJ norm: largest error %.3g\n", err);
    assert_true(err <= 1e-4);
    mb_bake_result_free(&r);
}

/* The pass's smoothness for mean normal length l over base smoothness 0.5 (HDRP's vMF rule). */
static double smoothness_of_length(double l)
{
    const double alpha2 = pow(0.5 * 0.5, 2), v = (1 - l * l) / (4 * (3 * l - l * l * l));
    const double a2 = fmin(1.0, alpha2 + fmin(1.0, 2 * v));
    return 1 - pow(a2, 0.25);
}

static void test_fine_bumps(void **state)
{
    (void)state;
    write_map(mb_test_path("bumps.png"), MAP, bump_normal);
    const char *high = write_high("bumps", "bumps.png", 1, 0);
    mb_bake_result r;
    bake(high, BIT(MB_SIG_FILTERED_SMOOTHNESS), 2, &r);
    const int d = MAP / W;
    double worst = 0, mean_error = 0, mean = 0;
    for (int y = 0; y < W; ++y)
        for (int x = 0; x < W; ++x) {
            double sum[3] = {0, 0, 0};
            for (int j = 0; j < d; ++j)
                for (int i = 0; i < d; ++i) {
                    double n[3];
                    decoded(bump_normal, x * d + i, y * d + j, n);
                    for (int c = 0; c < 3; ++c)
                        sum[c] += n[c] / (d * d);
                }
            const double exact = smoothness_of_length(sqrt(sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]));
            const double got = r.signals[MB_SIG_FILTERED_SMOOTHNESS][(size_t)y * W + x];
            worst = fmax(worst, fabs(got - exact));
            mean_error += (got - exact) / (W * W);
            mean += got / (W * W);
            if (!x && !y)
                printf("# fine bumps: exact %.4f\n", exact);
        }
    printf("# fine bumps: mean smoothness %.4f, mean error %.4f, largest %.4f\n", mean, mean_error, worst);
    assert_true(worst <= 0.01);
    assert_true(fabs(mean_error) <= 0.01);
    mb_bake_result_free(&r);
}

static void test_threads_same_bits(void **state)
{
    (void)state;
    write_map(mb_test_path("bumps_t.png"), MAP, bump_normal);
    const char *high = write_high("bumps_t", "bumps_t.png", 1, 1);
    mb_bake_result one, two;
    const mb_signal_set signals = NORMAL_SIGNALS | BIT(MB_SIG_FILTERED_SMOOTHNESS);
    bake(high, signals, 1, &one);
    bake(high, signals, 2, &two);
    int perturbed = 0;
    for (size_t t = 0; t < (size_t)W * W; ++t)
        perturbed |= one.signals[MB_SIG_FILTERED_SMOOTHNESS][t] < 0.45f;
    assert_true(perturbed);
    mb_test_same_planes(&one, &two);
    mb_bake_result_free(&one);
    mb_bake_result_free(&two);
}

static int setup(void **state)
{
    (void)state;
    return mb_test_scratch_dir("bake_normal_map") ? 0 : -1;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_constant_tilt),
        cmocka_unit_test(test_ao_reads_geometry),
        cmocka_unit_test(test_obj_norm),
        cmocka_unit_test(test_fine_bumps),
        cmocka_unit_test(test_threads_same_bits),
    };
    return cmocka_run_group_tests(tests, setup, mb_test_scratch_teardown);
}
