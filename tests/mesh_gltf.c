/* mesh_gltf.c - glTF loading through tinygltf (mesh/gltf_tinygltf.cpp). Every input is written
 * here by hand (JSON text with base64 data-URI buffers, and a hand-assembled GLB), so each
 * test knows the exact answer: node transforms, primitive modes, index and attribute encodings,
 * sparse accessors, materials, and the malformed files that must fail with a clear message. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "maskbake.h"
#include "gltf_synth.h"
#include "mesh/gltf_tinygltf.h"
#include "pack/gltf_write_tinygltf.h"
#include "test_util.h"

/* ------------------------------------------------------------------ helpers */

static int setup_dir(void **state)
{
    (void)state;
    return mb_test_scratch_dir("mesh_gltf") ? 0 : -1;
}

static void expect_position(const mb_mesh *m, size_t v, double x, double y, double z)
{
    assert_true(v < m->vertex_count);
    const double *p = m->positions + 3 * v;
    if (fabs(p[0] - x) > 1e-6 || fabs(p[1] - y) > 1e-6 || fabs(p[2] - z) > 1e-6)
        fail_msg("vertex %zu at (%g %g %g), expected (%g %g %g)", v, p[0], p[1], p[2], x, y, z);
}

static void expect_normal(const mb_mesh *m, size_t v, double x, double y, double z)
{
    assert_non_null(m->normals);
    double l = sqrt(x * x + y * y + z * z);
    const float *n = m->normals + 3 * v;
    if (fabs(n[0] - x / l) > 1e-5 || fabs(n[1] - y / l) > 1e-5 || fabs(n[2] - z / l) > 1e-5)
        fail_msg("normal %zu is (%g %g %g), expected (%g %g %g)", v, n[0], n[1], n[2], x / l, y / l, z / l);
}

static void expect_triangle(const mb_mesh *m, size_t t, uint32_t a, uint32_t b, uint32_t c)
{
    assert_true(t < m->triangle_count);
    const uint32_t *i = m->indices + 3 * t;
    if (i[0] != a || i[1] != b || i[2] != c)
        fail_msg("triangle %zu is (%u %u %u), expected (%u %u %u)", t, i[0], i[1], i[2], a, b, c);
}

/* The failure contract: the code, one line, and the file named. */
static void expect_input_error(const char *path, const char *also)
{
    mb_mesh m;
    mb_error err = {{0}};
    mb_result r = mb_gltf_load_mesh(path, &m, &err);
    assert_int_equal(r, MB_ERR_INPUT);
    assert_null(m.positions);
    assert_int_equal(m.triangle_count, 0);
    if (!strstr(err.message, path))
        fail_msg("message does not name %s: %s", path, err.message);
    if (also && !strstr(err.message, also))
        fail_msg("message does not mention \"%s\": %s", also, err.message);
    assert_null(strchr(err.message, '\n'));
}

static const float tri_pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};

/* ------------------------------------------------------------------ tests */

/* Translation + scale on a root, a rotated parent over a non-uniformly scaled child, and a
 * mirrored root (negative determinant: winding reversed, normals still outward). */
static void test_node_transforms(void **state)
{
    (void)state;
    blob b = {{0}, 0};
    const float s = 0.70710678f;
    const float nrm[9] = {s, s, 0, s, s, 0, s, s, 0};
    const uint32_t idx[3] = {0, 1, 2};
    size_t op = blob_add(&b, tri_pos, sizeof tri_pos), on = blob_add(&b, nrm, sizeof nrm),
           oi = blob_add(&b, idx, sizeof idx);
    char fmt[4096];
    snprintf(fmt, sizeof fmt,
             "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0,1,3]}],"
             "\"nodes\":[{\"mesh\":0,\"translation\":[1,2,3],\"scale\":[2,2,2]},"
             "{\"rotation\":[0,0,0.70710678,0.70710678],\"children\":[2]},"
             "{\"mesh\":0,\"translation\":[0,0,5],\"scale\":[1,3,1]},"
             "{\"mesh\":0,\"scale\":[-1,1,1]}],"
             "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0,\"NORMAL\":1},\"indices\":2}]}],"
             "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,0]},"
             "{\"bufferView\":1,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
             "{\"bufferView\":2,\"componentType\":5125,\"count\":3,\"type\":\"SCALAR\"}],"
             "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":36},"
             "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":12}],"
             DATA_URI_BUFFER "}", op, on, oi);
    const char *path = write_gltf("transforms.gltf", fmt, &b);

    mb_mesh m;
    mb_error err = {{0}};
    mb_gltf_load_info info;
    assert_int_equal(mb_gltf_load_mesh_info(path, NULL, &m, &info, &err), MB_OK);
    assert_int_equal(m.vertex_count, 9);
    assert_int_equal(m.triangle_count, 3);
    assert_int_equal(info.mesh_instances, 3);
    /* Root 0: p' = 2 p + (1, 2, 3). */
    expect_position(&m, 0, 1, 2, 3);
    expect_position(&m, 1, 3, 2, 3);
    expect_position(&m, 2, 1, 4, 3);
    expect_normal(&m, 0, 1, 1, 0);
    expect_triangle(&m, 0, 0, 1, 2);
    /* Child under a 90 degree turn about z: p' = Rz (x, 3y, z + 5) = (-3y, x, z + 5). */
    expect_position(&m, 3, 0, 0, 5);
    expect_position(&m, 4, 0, 1, 5);
    expect_position(&m, 5, -3, 0, 5);
    /* Normal by the inverse-transpose: diag(1, 1/3, 1) (1, 1, 0) = (1, 1/3, 0), then rotated. */
    expect_normal(&m, 3, -1.0 / 3.0, 1, 0);
    expect_triangle(&m, 1, 3, 4, 5);
    /* Mirror: x negated, normal (-1, 1, 0), winding reversed to stay front-facing. */
    expect_position(&m, 7, -1, 0, 0);
    expect_normal(&m, 6, -1, 1, 0);
    expect_triangle(&m, 2, 6, 8, 7);
    assert_null(m.uvs);
    assert_null(m.materials);
    mb_mesh_free(&m);
}

/* Non-indexed triangles, a strip with u8 indices and a fan with u16 indices; points skipped. */
static void test_modes_and_index_types(void **state)
{
    (void)state;
    blob b = {{0}, 0};
    const float pos[18] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 2, 0, 0, 2, 1, 0};
    const uint8_t strip[4] = {0, 1, 2, 3};
    const uint16_t fan[5] = {0, 1, 2, 3, 4};
    size_t op = blob_add(&b, pos, sizeof pos), os = blob_add(&b, strip, sizeof strip),
           of = blob_add(&b, fan, sizeof fan);
    char fmt[4096];
    snprintf(fmt, sizeof fmt,
             "{\"asset\":{\"version\":\"2.0\"},\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
             "\"meshes\":[{\"primitives\":["
             "{\"attributes\":{\"POSITION\":0}},"
             "{\"attributes\":{\"POSITION\":0},\"indices\":1,\"mode\":5},"
             "{\"attributes\":{\"POSITION\":0},\"indices\":2,\"mode\":6},"
             "{\"attributes\":{\"POSITION\":0},\"mode\":0}]}],"
             "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":6,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[2,1,0]},"
             "{\"bufferView\":1,\"componentType\":5121,\"count\":4,\"type\":\"SCALAR\"},"
             "{\"bufferView\":2,\"componentType\":5123,\"count\":5,\"type\":\"SCALAR\"}],"
             "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":72},{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":4},"
             "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":10}],"
             DATA_URI_BUFFER "}", op, os, of);
    const char *path = write_gltf("modes.gltf", fmt, &b);

    mb_mesh m;
    mb_error err = {{0}};
    mb_gltf_load_info info;
    assert_int_equal(mb_gltf_load_mesh_info(path, NULL, &m, &info, &err), MB_OK);
    assert_int_equal(info.primitives_loaded, 3);
    assert_int_equal(info.primitives_skipped, 1);
    /* The primitives differ only in indices and mode: they share one vertex range. */
    assert_int_equal(m.vertex_count, 6);
    assert_int_equal(m.triangle_count, 2 + 2 + 3);
    expect_triangle(&m, 0, 0, 1, 2);
    expect_triangle(&m, 1, 3, 4, 5);
    /* Strip: (v0 v1 v2), (v1 v3 v2): every triangle keeps the first one's winding. */
    expect_triangle(&m, 2, 0, 1, 2);
    expect_triangle(&m, 3, 1, 3, 2);
    /* Fan: (v1 v2 v0), (v2 v3 v0), (v3 v4 v0). */
    expect_triangle(&m, 4, 1, 2, 0);
    expect_triangle(&m, 5, 2, 3, 0);
    expect_triangle(&m, 6, 3, 4, 0);
    expect_position(&m, 4, 2, 0, 0);
    mb_mesh_free(&m);
}

/* Interleaved POSITION + COLOR_0 (vec3) with byteStride 24, normalized u16 UVs, and sparse
 * accessors (one over data, one with no bufferView at all). */
static void test_attribute_encodings(void **state)
{
    (void)state;
    blob b = {{0}, 0};
    const float inter[18] = {0, 0, 0, 0.25f, 0.5f, 0.75f, 1, 0, 0, 1, 0, 0, 0, 1, 0, 0, 1, 0};
    const uint16_t uv[6] = {0, 0, 65535, 0, 0, 32768};
    const uint8_t sp_idx[1] = {1};
    const float sp_val[3] = {5, 6, 7};
    const uint16_t sp_idx2[3] = {0, 1, 2};
    const float sp_val2[9] = {10, 0, 0, 11, 0, 0, 10, 1, 0};
    size_t o0 = blob_add(&b, inter, sizeof inter), o1 = blob_add(&b, uv, sizeof uv),
           o2 = blob_add(&b, sp_idx, sizeof sp_idx), o3 = blob_add(&b, sp_val, sizeof sp_val),
           o4 = blob_add(&b, sp_idx2, sizeof sp_idx2), o5 = blob_add(&b, sp_val2, sizeof sp_val2);
    char fmt[4096];
    snprintf(fmt, sizeof fmt,
             "{\"asset\":{\"version\":\"2.0\"},\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
             "\"meshes\":[{\"primitives\":["
             "{\"attributes\":{\"POSITION\":0,\"COLOR_0\":1,\"TEXCOORD_0\":2}},"
             "{\"attributes\":{\"POSITION\":3}}]}],"
             "\"accessors\":["
             "{\"bufferView\":0,\"byteOffset\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[5,6,7],"
             "\"sparse\":{\"count\":1,\"indices\":{\"bufferView\":2,\"componentType\":5121},\"values\":{\"bufferView\":3}}},"
             "{\"bufferView\":0,\"byteOffset\":12,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
             "{\"bufferView\":1,\"componentType\":5123,\"normalized\":true,\"count\":3,\"type\":\"VEC2\"},"
             "{\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"min\":[10,0,0],\"max\":[11,1,0],"
             "\"sparse\":{\"count\":3,\"indices\":{\"bufferView\":4,\"componentType\":5123},\"values\":{\"bufferView\":5}}}],"
             "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":72,\"byteStride\":24},"
             "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":12},{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":1},"
             "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":12},{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":6},"
             "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":36}],"
             DATA_URI_BUFFER "}", o0, o1, o2, o3, o4, o5);
    const char *path = write_gltf("attributes.gltf", fmt, &b);

    mb_mesh m;
    mb_error err = {{0}};
    assert_int_equal(mb_gltf_load_mesh(path, &m, &err), MB_OK);
    assert_int_equal(m.vertex_count, 6);
    assert_int_equal(m.triangle_count, 2);
    expect_position(&m, 0, 0, 0, 0);
    expect_position(&m, 1, 5, 6, 7); /* the sparse substitution */
    expect_position(&m, 2, 0, 1, 0); /* read through the 24-byte stride */
    expect_position(&m, 3, 10, 0, 0);
    expect_position(&m, 5, 10, 1, 0);
    /* Colours: vec3 -> alpha 1; the second primitive has none -> glTF's white. */
    assert_non_null(m.colors);
    assert_float_equal(m.colors[0], 0.25f, 1e-7);
    assert_float_equal(m.colors[1], 0.5f, 1e-7);
    assert_float_equal(m.colors[2], 0.75f, 1e-7);
    assert_float_equal(m.colors[3], 1.0f, 0);
    assert_float_equal(m.colors[4 * 1 + 0], 1.0f, 0);
    assert_float_equal(m.colors[4 * 4 + 2], 1.0f, 0);
    /* UVs per corner: normalized u16 -> c / 65535, no v flip; none on the second primitive. */
    assert_non_null(m.uvs);
    assert_float_equal(m.uvs[0], 0.0f, 0);
    assert_float_equal(m.uvs[2], 1.0f, 1e-7);
    assert_float_equal(m.uvs[3], 0.0f, 0);
    assert_float_equal(m.uvs[5], 32768.0f / 65535.0f, 1e-7);
    for (int i = 6; i < 12; ++i)
        assert_float_equal(m.uvs[i], 0.0f, 0);
    assert_null(m.normals);
    mb_mesh_free(&m);
}

/* Two materials with factors, a primitive without a material (-> "default"), and per-corner
 * UVs copied from the vertices (a shared vertex gives its UV to every corner). */
static void test_materials(void **state)
{
    (void)state;
    blob b = {{0}, 0};
    const float pos[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
    const float uv[8] = {0, 1, 1, 1, 0, 0, 1, 0};
    const uint16_t idx[6] = {0, 1, 2, 2, 1, 3};
    size_t op = blob_add(&b, pos, sizeof pos), ou = blob_add(&b, uv, sizeof uv), oi = blob_add(&b, idx, sizeof idx);
    char fmt[4096];
    snprintf(fmt, sizeof fmt,
             "{\"asset\":{\"version\":\"2.0\"},\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
             "\"materials\":[{\"name\":\"red\",\"pbrMetallicRoughness\":{\"baseColorFactor\":[1,0,0,0.5],"
             "\"metallicFactor\":0.25,\"roughnessFactor\":0.75}},"
             "{\"name\":\"blue\",\"pbrMetallicRoughness\":{\"baseColorFactor\":[0,0,1,1],\"metallicFactor\":0}}],"
             "\"meshes\":[{\"primitives\":["
             "{\"attributes\":{\"POSITION\":0,\"TEXCOORD_0\":1},\"indices\":2,\"material\":1},"
             "{\"attributes\":{\"POSITION\":0,\"TEXCOORD_0\":1},\"indices\":2,\"material\":0},"
             "{\"attributes\":{\"POSITION\":0,\"TEXCOORD_0\":1},\"indices\":2}]}],"
             "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":4,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,0]},"
             "{\"bufferView\":1,\"componentType\":5126,\"count\":4,\"type\":\"VEC2\"},"
             "{\"bufferView\":2,\"componentType\":5123,\"count\":6,\"type\":\"SCALAR\"}],"
             "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":48},{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":32},"
             "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":12}],"
             DATA_URI_BUFFER "}", op, ou, oi);
    const char *path = write_gltf("materials.gltf", fmt, &b);

    mb_mesh m;
    mb_error err = {{0}};
    assert_int_equal(mb_gltf_load_mesh(path, &m, &err), MB_OK);
    assert_int_equal(m.triangle_count, 6);
    assert_int_equal(m.material_count, 3);
    assert_string_equal(m.materials[0].name, "red");
    assert_float_equal(m.materials[0].base_color[0], 1.0f, 0);
    assert_float_equal(m.materials[0].base_color[3], 0.5f, 0);
    assert_float_equal(m.materials[0].metallic, 0.25f, 1e-7);
    assert_float_equal(m.materials[0].roughness, 0.75f, 1e-7);
    assert_string_equal(m.materials[1].name, "blue");
    assert_float_equal(m.materials[1].base_color[2], 1.0f, 0);
    assert_float_equal(m.materials[1].metallic, 0.0f, 0);
    assert_float_equal(m.materials[1].roughness, 1.0f, 0); /* glTF's default */
    assert_string_equal(m.materials[2].name, "default");
    const uint32_t want[6] = {1, 1, 0, 0, 2, 2};
    for (int t = 0; t < 6; ++t)
        assert_int_equal(m.triangle_materials[t], want[t]);
    /* Triangle 1 = vertices (2, 1, 3): corners carry their vertex's UV. */
    const float want_uv[6] = {0, 0, 1, 1, 1, 0};
    for (int i = 0; i < 6; ++i)
        assert_float_equal(m.uvs[6 + i], want_uv[i], 0);
    mb_mesh_free(&m);
}

/* No scenes: every root node; a default scene other than 0 is honoured. */
static void test_scene_selection(void **state)
{
    (void)state;
    blob b = {{0}, 0};
    size_t op = blob_add(&b, tri_pos, sizeof tri_pos);
    /* Node 1 is node 0's child, so the roots are 0 and 2: three instances in all. */
    const char *nodes = "\"nodes\":[{\"mesh\":0,\"children\":[1]},{\"mesh\":0,\"translation\":[0,0,1]},"
                        "{\"mesh\":0,\"translation\":[0,0,2]}],";
    const char *scenes[2] = {"", "\"scene\":1,\"scenes\":[{\"nodes\":[0]},{\"nodes\":[2]}],"};
    const char *names[2] = {"noscene.gltf", "scene1.gltf"};
    for (int k = 0; k < 2; ++k) {
        char fmt[4096];
        snprintf(fmt, sizeof fmt,
                 "{\"asset\":{\"version\":\"2.0\"},%s%s"
                 "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
                 "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,0]}],"
                 "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":36}]," DATA_URI_BUFFER "}",
                 scenes[k], nodes, op);
        mb_mesh m;
        mb_error err = {{0}};
        assert_int_equal(mb_gltf_load_mesh(write_gltf(names[k], fmt, &b), &m, &err), MB_OK);
        if (k == 0) {
            assert_int_equal(m.triangle_count, 3);
            expect_position(&m, 3, 0, 0, 1);
            expect_position(&m, 6, 0, 0, 2);
        } else {
            assert_int_equal(m.triangle_count, 1);
            expect_position(&m, 0, 0, 0, 2);
        }
        mb_mesh_free(&m);
    }
}

/* A GLB assembled by hand: JSON chunk + BIN chunk, one triangle under a translated node. */
static unsigned char *hand_glb(uint32_t *size)
{
    blob b = {{0}, 0};
    const uint32_t idx[3] = {0, 1, 2};
    blob_add(&b, tri_pos, sizeof tri_pos);
    blob_add(&b, idx, sizeof idx);
    char json[2048];
    int n = snprintf(json, sizeof json,
                     "{\"asset\":{\"version\":\"2.0\"},\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0,\"translation\":[0,1,0]}],"
                     "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1}]}],"
                     "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,0]},"
                     "{\"bufferView\":1,\"componentType\":5125,\"count\":3,\"type\":\"SCALAR\"}],"
                     "\"bufferViews\":[{\"buffer\":0,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":36,\"byteLength\":12}],"
                     "\"buffers\":[{\"byteLength\":%zu}]}", b.size);
    while (n % 4)
        json[n++] = ' ';
    uint32_t json_len = (uint32_t)n, bin_len = (uint32_t)b.size;
    uint32_t total = 12 + 8 + json_len + 8 + bin_len;
    unsigned char *glb = malloc(total);
    uint32_t head[3] = {0x46546C67u, 2, total}, jc[2] = {json_len, 0x4E4F534Au}, bc[2] = {bin_len, 0x004E4942u};
    memcpy(glb, head, 12);
    memcpy(glb + 12, jc, 8);
    memcpy(glb + 20, json, json_len);
    memcpy(glb + 20 + json_len, bc, 8);
    memcpy(glb + 28 + json_len, b.data, bin_len);
    *size = total;
    return glb;
}

/* The hand-made GLB loads; the same file cut short fails. */
static void test_glb_and_truncated_glb(void **state)
{
    (void)state;
    uint32_t total;
    unsigned char *glb = hand_glb(&total);
    const char *path = mb_test_path("hand.glb");
    mb_test_write_file(path, glb, total);
    mb_mesh m;
    mb_error err = {{0}};
    assert_int_equal(mb_gltf_load_mesh(path, &m, &err), MB_OK);
    assert_int_equal(m.triangle_count, 1);
    expect_position(&m, 2, 0, 2, 0);
    mb_mesh_free(&m);

    const char *cut = mb_test_path("truncated.glb");
    mb_test_write_file(cut, glb, total - 20); /* the BIN chunk loses its last 20 bytes */
    expect_input_error(cut, NULL);
    mb_test_write_file(cut, glb, 30); /* inside the JSON chunk */
    expect_input_error(cut, NULL);
    free(glb);
}

/* Every truncation and a deterministic sweep of byte corruptions of the GLB: each load either
 * succeeds with a consistent mesh or fails with MB_ERR_INPUT naming the file; none crashes
 * (run under MB_SANITIZE=ON to catch out-of-bounds reads). */
static void test_corrupted_files(void **state)
{
    (void)state;
    uint32_t total;
    unsigned char *glb = hand_glb(&total);
    unsigned char *bad = malloc(total);
    const char *path = mb_test_path("corrupt.glb");
    uint32_t rng = 12345u;
    size_t ok = 0, failed = 0;
    for (uint32_t trial = 0; trial < total + 400; ++trial) {
        uint32_t len = total;
        memcpy(bad, glb, total);
        if (trial < total) {
            len = trial; /* every truncation */
        } else {
            for (int k = 0; k < 3; ++k) { /* three random bytes replaced */
                rng = rng * 1664525u + 1013904223u;
                uint32_t at = (rng >> 8) % total;
                rng = rng * 1664525u + 1013904223u;
                bad[at] = (unsigned char)(rng >> 24);
            }
        }
        mb_test_write_file(path, bad, len);
        mb_mesh m;
        mb_error err = {{0}};
        mb_result r = mb_gltf_load_mesh(path, &m, &err);
        if (r == MB_OK) {
            ++ok;
            for (size_t i = 0; i < 3 * m.triangle_count; ++i)
                assert_true(m.indices[i] < m.vertex_count);
            mb_mesh_free(&m);
        } else {
            ++failed;
            assert_true(r == MB_ERR_INPUT || r == MB_ERR_NOMEM);
            assert_non_null(strstr(err.message, path));
            assert_null(strchr(err.message, '\n'));
        }
    }
    assert_true(failed >= total); /* every truncation fails */
    (void)ok;
    free(bad);
    free(glb);
}

/* Node graphs glTF forbids: a cycle and a child with two parents; and an accessor with no
 * data whose count is absurd. */
static void test_bad_hierarchy_and_counts(void **state)
{
    (void)state;
    blob b = {{0}, 0};
    size_t op = blob_add(&b, tri_pos, sizeof tri_pos);
    const char *graphs[3] = {
        "\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"children\":[1]},{\"mesh\":0,\"children\":[0]}],",
        "\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"children\":[1,2]},{\"children\":[3]},{\"children\":[3]},{\"mesh\":0}],",
        "\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":1}],",
    };
    const char *names[3] = {"cycle.gltf", "two_parents.gltf", "huge_count.gltf"};
    for (int k = 0; k < 3; ++k) {
        char fmt[4096];
        snprintf(fmt, sizeof fmt,
                 "{\"asset\":{\"version\":\"2.0\"},%s"
                 "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]},"
                 "{\"primitives\":[{\"attributes\":{\"POSITION\":1}}]}],"
                 "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,0]},"
                 "{\"componentType\":5126,\"count\":4000000000,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,0]}],"
                 "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":36}]," DATA_URI_BUFFER "}",
                 graphs[k], op);
        expect_input_error(write_gltf(names[k], fmt, &b), k < 2 ? "reached twice" : "count");
    }
}

static void test_missing_bin(void **state)
{
    (void)state;
    const char *json =
        "{\"asset\":{\"version\":\"2.0\"},\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
        "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
        "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,0]}],"
        "\"bufferViews\":[{\"buffer\":0,\"byteLength\":36}],\"buffers\":[{\"byteLength\":36,\"uri\":\"gone.bin\"}]}";
    const char *path = mb_test_path("missing_bin.gltf");
    remove(mb_test_path("gone.bin"));
    mb_test_write_file(path, json, strlen(json));
    expect_input_error(path, "gone.bin");
}

/* Index 5 of a 3-vertex primitive. */
static void test_index_out_of_range(void **state)
{
    (void)state;
    blob b = {{0}, 0};
    const uint16_t idx[4] = {0, 1, 5, 0};
    size_t op = blob_add(&b, tri_pos, sizeof tri_pos), oi = blob_add(&b, idx, sizeof idx);
    char fmt[4096];
    snprintf(fmt, sizeof fmt,
             "{\"asset\":{\"version\":\"2.0\"},\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
             "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1}]}],"
             "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,0]},"
             "{\"bufferView\":1,\"componentType\":5123,\"count\":3,\"type\":\"SCALAR\"}],"
             "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":8}],"
             DATA_URI_BUFFER "}", op, oi);
    expect_input_error(write_gltf("bad_index.gltf", fmt, &b), "index 5");
}

/* Accessors reaching past their data, and a byteStride that is not a multiple of the
 * component size (ByteStride() == -1). */
static void test_bad_accessor_ranges(void **state)
{
    (void)state;
    blob b = {{0}, 0};
    size_t op = blob_add(&b, tri_pos, sizeof tri_pos);
    const char *shape =
        "{\"asset\":{\"version\":\"2.0\"},\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
        "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
        "\"accessors\":[{\"bufferView\":0,\"byteOffset\":%d,\"componentType\":5126,\"count\":%d,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,0]}],"
        "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":%d%s}],";
    struct { int offset, count, view_length; const char *extra; const char *name; } cases[] = {
        {0, 4, 36, "", "count_past_view.gltf"},     /* 4 * 12 > 36 */
        {4, 3, 36, "", "offset_past_view.gltf"},    /* 4 + 36 > 36 */
        {0, 3, 48, "", "view_past_buffer.gltf"},    /* view longer than the 36-byte buffer */
        {0, 2, 36, ",\"byteStride\":14", "bad_stride.gltf"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        char part[2048], fmt[4096];
        snprintf(part, sizeof part, shape, cases[i].offset, cases[i].count, op, cases[i].view_length, cases[i].extra);
        snprintf(fmt, sizeof fmt, "%s%s}", part, DATA_URI_TAIL);
        expect_input_error(write_gltf(cases[i].name, fmt, &b), NULL);
    }
    /* Not JSON at all. */
    const char *junk = mb_test_path("junk.gltf");
    mb_test_write_file(junk, "{\"asset\": [", 11);
    expect_input_error(junk, NULL);
    expect_input_error(mb_test_path("does_not_exist.gltf"), NULL);
}

static int file_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

/* mb_gltf_save_mesh -> mb_gltf_load_mesh keeps everything it writes, as .gltf + .bin and as .glb. */
static void test_save_roundtrip(void **state)
{
    (void)state;
    mb_mesh m;
    mb_error err = {{0}};
    assert_int_equal(mb_mesh_alloc(&m, 4, 2, 1, 1, 1, &err), MB_OK);
    const double pos[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0.5};
    const uint32_t idx[6] = {0, 1, 2, 2, 1, 3};
    const float uv[12] = {0, 1, 1, 1, 0, 0, 0.5f, 0.25f, 1, 1, 1, 0}; /* vertex 2 has two UVs: a seam */
    memcpy(m.positions, pos, sizeof pos);
    memcpy(m.indices, idx, sizeof idx);
    memcpy(m.uvs, uv, sizeof uv);
    for (int v = 0; v < 4; ++v) {
        m.normals[3 * v + 2] = 1;
        for (int c = 0; c < 4; ++c)
            m.colors[4 * v + c] = 0.1f * (float)(v + c);
    }
    m.material_count = 2;
    m.materials = calloc(2, sizeof *m.materials);
    m.triangle_materials = calloc(2, sizeof *m.triangle_materials);
    snprintf(m.materials[0].name, sizeof m.materials[0].name, "a");
    snprintf(m.materials[1].name, sizeof m.materials[1].name, "b");
    for (int i = 0; i < 2; ++i) {
        for (int c = 0; c < 4; ++c)
            m.materials[i].base_color[c] = 1;
        m.materials[i].metallic = 0.5f * (float)i;
        m.materials[i].roughness = 0.3f;
    }
    m.triangle_materials[0] = 1;
    m.triangle_materials[1] = 0;

    const char *names[2] = {"roundtrip.gltf", "roundtrip.glb"};
    for (int k = 0; k < 2; ++k) {
        const char *path = mb_test_path(names[k]);
        assert_int_equal(mb_gltf_save_mesh(path, &m, &err), MB_OK);
        if (k == 0)
            assert_true(file_exists(mb_test_path("roundtrip.bin")));
        mb_mesh r;
        assert_int_equal(mb_gltf_load_mesh(path, &r, &err), MB_OK);
        assert_int_equal(r.triangle_count, 2);
        assert_int_equal(r.vertex_count, 5); /* vertex 2 split by its two UVs */
        assert_non_null(r.normals);
        assert_non_null(r.colors);
        assert_int_equal(r.material_count, 2);
        for (size_t t = 0; t < 2; ++t) {
            /* One primitive per material, in first-use order: material b's triangle comes first. */
            size_t src = t == 0 ? 0 : 1;
            assert_string_equal(r.materials[r.triangle_materials[t]].name, src == 0 ? "b" : "a");
            for (int c = 0; c < 3; ++c) {
                uint32_t sv = idx[3 * src + (size_t)c], rv = r.indices[3 * t + (size_t)c];
                for (int i = 0; i < 3; ++i) {
                    assert_float_equal(r.positions[3 * rv + (size_t)i], pos[3 * sv + (size_t)i], 1e-7);
                    assert_float_equal(r.normals[3 * rv + (size_t)i], m.normals[3 * sv + (size_t)i], 0);
                }
                for (int i = 0; i < 4; ++i)
                    assert_float_equal(r.colors[4 * rv + (size_t)i], m.colors[4 * sv + (size_t)i], 0);
                assert_float_equal(r.uvs[6 * t + 2 * (size_t)c], uv[6 * src + 2 * (size_t)c], 0);
                assert_float_equal(r.uvs[6 * t + 2 * (size_t)c + 1], uv[6 * src + 2 * (size_t)c + 1], 0);
            }
        }
        assert_float_equal(r.materials[r.triangle_materials[1]].roughness, 0.3f, 1e-7);
        assert_float_equal(r.materials[r.triangle_materials[0]].metallic, 0.5f, 1e-7);
        mb_mesh_free(&r);
    }
    /* A binary request on a .gltf name is a usage error, and nothing is left behind. */
    mb_gltf_write_options o = {0};
    o.binary = 1;
    assert_int_equal(mb_gltf_write(mb_test_path("wrong.gltf"), &m, &o, &err), MB_ERR_USAGE);
    assert_false(file_exists(mb_test_path("wrong.gltf")));
    /* An unwritable directory fails with MB_ERR_OUTPUT naming the file. */
    const char *bad = mb_test_path("no/such/dir/x.gltf");
    assert_int_equal(mb_gltf_save_mesh(bad, &m, &err), MB_ERR_OUTPUT);
    assert_non_null(strstr(err.message, bad));
    mb_mesh_free(&m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_node_transforms),
        cmocka_unit_test(test_modes_and_index_types),
        cmocka_unit_test(test_attribute_encodings),
        cmocka_unit_test(test_materials),
        cmocka_unit_test(test_scene_selection),
        cmocka_unit_test(test_glb_and_truncated_glb),
        cmocka_unit_test(test_corrupted_files),
        cmocka_unit_test(test_bad_hierarchy_and_counts),
        cmocka_unit_test(test_missing_bin),
        cmocka_unit_test(test_index_out_of_range),
        cmocka_unit_test(test_bad_accessor_ranges),
        cmocka_unit_test(test_save_roundtrip),
    };
    return cmocka_run_group_tests(tests, setup_dir, mb_test_scratch_teardown);
}
