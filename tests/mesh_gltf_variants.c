/* mesh_gltf_variants.c - the glTF variants real exporters write, each generated here with a
 * known answer: required extensions (Draco named before any buffer is read, unknown ones
 * refused, harmless ones accepted), EXT_meshopt_compression encoded with Debian's
 * meshoptimizer (filters, index codecs, fallback buffers with and without data),
 * KHR_mesh_quantization with dequantizing node transforms, KHR_texture_transform per
 * material (the gltfpack way of dequantizing UVs), UV set selection, several materials, and
 * the bad input of issue 9: missing, empty, directory and FIFO files and buffers, NaN and Inf
 * in any attribute, and counts of 2^32. */
#define _XOPEN_SOURCE 700
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <meshoptimizer.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "gltf_synth.h"
#include "maskbake.h"
#include "mesh/gltf_tinygltf.h"
#include "test_util.h"

static int setup_dir(void **state)
{
    (void)state;
    /* A load that blocked on a FIFO would hang the suite: fail the run instead. */
    alarm(120);
    return mb_test_scratch_dir("mesh_gltf_variants") ? 0 : -1;
}

/* Loads path through mb_mesh_load (uv_set as given), expecting MB_ERR_INPUT, a one-line
 * message naming the file and containing `also`, and a zeroed mesh. */
static void expect_load_error(const char *path, int uv_set, const char *also)
{
    mb_mesh m;
    memset(&m, 0x5a, sizeof m);
    mb_error err = {{0}};
    mb_load_options o = {.uv_set = uv_set};
    mb_result r = mb_mesh_load(path, &o, &m, &err);
    if (r != MB_ERR_INPUT || !strstr(err.message, path) || (also && !strstr(err.message, also)))
        fail_msg("load %s: result %d, message '%s' (wanted '%s')", path, r, err.message, also ? also : "");
    assert_null(strchr(err.message, '\n'));
    assert_null(m.positions);
    assert_int_equal(m.triangle_count, 0);
}

static void load_ok(const char *path, int uv_set, mb_mesh *m)
{
    mb_error err = {{0}};
    mb_load_options o = {.uv_set = uv_set};
    if (mb_mesh_load(path, &o, m, &err) != MB_OK)
        fail_msg("load %s: %s", path, err.message);
}

static void expect_close(double got, double want, double tol, const char *what, size_t i)
{
    if (!(fabs(got - want) <= tol))
        fail_msg("%s %zu: %.9g, expected %.9g", what, i, got, want);
}

/* ------------------------------------------------------------------ required extensions */

/* A Draco primitive as Khronos' Duck/glTF-Draco has it: accessors without bufferViews, the
 * compressed stream in a bufferView named by the primitive's extension. */
static const char *draco_json(const char *required, const char *buffer)
{
    static char json[2048];
    snprintf(json, sizeof json,
             "{\"asset\":{\"version\":\"2.0\"},\"extensionsUsed\":[\"KHR_draco_mesh_compression\"],%s"
             "\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
             "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1,\"extensions\":"
             "{\"KHR_draco_mesh_compression\":{\"bufferView\":0,\"attributes\":{\"POSITION\":0}}}}]}],"
             "\"accessors\":[{\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,0]},"
             "{\"componentType\":5123,\"count\":3,\"type\":\"SCALAR\"}],"
             "\"bufferViews\":[{\"buffer\":0,\"byteLength\":16}],\"buffers\":[%s]}",
             required, buffer);
    return json;
}

static void test_draco_is_named(void **state)
{
    (void)state;
    const char *draco = "uses KHR_draco_mesh_compression, which maskbake does not decode: re-export the file "
                        "without Draco compression";
    const char *req = "\"extensionsRequired\":[\"KHR_draco_mesh_compression\"],";
    blob b = {{0}, 0};
    const unsigned char junk[16] = {0xde, 0xad};
    blob_add(&b, junk, sizeof junk);
    const char *glb = write_glb("draco.glb", draco_json(req, "{\"byteLength\":16}"), &b);
    expect_load_error(glb, 0, draco);
    /* The check comes before any buffer is read: a missing .bin does not hide it. */
    const char *gltf = mb_test_write_text(mb_test_path("draco.gltf"),
                                          draco_json(req, "{\"byteLength\":16,\"uri\":\"not-there.bin\"}"));
    expect_load_error(gltf, 0, draco);
    /* Draco used but not required: the file carries uncompressed accessors, which load. */
    const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const uint16_t idx[4] = {0, 1, 2, 0};
    blob u = {{0}, 0};
    size_t op = blob_add(&u, pos, sizeof pos), oi = blob_add(&u, idx, sizeof idx);
    char fmt[4096];
    snprintf(fmt, sizeof fmt,
             "{\"asset\":{\"version\":\"2.0\"},\"extensionsUsed\":[\"KHR_draco_mesh_compression\"],"
             "\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
             "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1,\"extensions\":"
             "{\"KHR_draco_mesh_compression\":{\"bufferView\":2,\"attributes\":{\"POSITION\":0}}}}]}],"
             "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,0]},"
             "{\"bufferView\":1,\"componentType\":5123,\"count\":3,\"type\":\"SCALAR\"}],"
             "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":6},"
             "{\"buffer\":0,\"byteLength\":4}]," DATA_URI_BUFFER "}",
             op, oi);
    mb_mesh m;
    load_ok(write_gltf("draco_optional.gltf", fmt, &u), 0, &m);
    assert_int_equal(m.triangle_count, 1);
    assert_float_equal(m.positions[3], 1.0, 0);
    mb_mesh_free(&m);
}

static const char *one_triangle(const char *name, const char *extensions)
{
    const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    blob b = {{0}, 0};
    size_t op = blob_add(&b, pos, sizeof pos);
    char fmt[4096];
    snprintf(fmt, sizeof fmt,
             "{\"asset\":{\"version\":\"2.0\"},%s\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
             "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
             "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,0]}],"
             "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":36}]," DATA_URI_BUFFER "}",
             extensions, op);
    return write_gltf(name, fmt, &b);
}

static void test_other_required_extensions(void **state)
{
    (void)state;
    /* Geometry that maskbake would read wrongly without the extension: refused by name. */
    expect_load_error(one_triangle("instancing.gltf", "\"extensionsRequired\":[\"EXT_mesh_gpu_instancing\"],"), 0,
                      "uses EXT_mesh_gpu_instancing, a required glTF extension that maskbake does not support");
    expect_load_error(one_triangle("unknown.gltf", "\"extensionsRequired\":[\"KHR_materials_emissive_strength\",\"ACME_warp\"],"),
                      0, "uses ACME_warp");
    expect_load_error(one_triangle("not_array.gltf", "\"extensionsRequired\":\"KHR_mesh_quantization\","), 0,
                      "extensionsRequired");
    /* Shading, texture formats, lights and metadata change nothing maskbake reads. */
    mb_mesh m;
    load_ok(one_triangle("harmless.gltf",
                         "\"extensionsRequired\":[\"KHR_materials_emissive_strength\",\"KHR_texture_basisu\","
                         "\"EXT_texture_webp\",\"KHR_lights_punctual\",\"KHR_mesh_quantization\",\"KHR_texture_transform\"],"),
            0, &m);
    assert_int_equal(m.triangle_count, 1);
    mb_mesh_free(&m);
}

/* ------------------------------------------------------------------ EXT_meshopt_compression */

enum { GRID = 8, GRID_V = (GRID + 1) * (GRID + 1), GRID_I = 6 * GRID * GRID };

/* A bumpy grid with unit normals and UVs on a 1/64 lattice (exact in the exponential filter). */
static void grid(float *pos, float *nrm4, float *uv, uint32_t *idx)
{
    for (int j = 0; j <= GRID; ++j)
        for (int i = 0; i <= GRID; ++i) {
            int v = j * (GRID + 1) + i;
            float x = (float)i / GRID, z = (float)j / GRID, y = 0.125f * (float)((i * 7 + j * 3) % 5);
            pos[3 * v] = x, pos[3 * v + 1] = y, pos[3 * v + 2] = z;
            float nx = 0.3f * (float)(i % 3) - 0.3f, nz = 0.2f * (float)(j % 4) - 0.3f, ny = 1.0f;
            float l = sqrtf(nx * nx + ny * ny + nz * nz);
            nrm4[4 * v] = nx / l, nrm4[4 * v + 1] = ny / l, nrm4[4 * v + 2] = nz / l, nrm4[4 * v + 3] = 1.0f;
            uv[2 * v] = (float)(i * 8) / 64.0f, uv[2 * v + 1] = (float)(j * 8) / 64.0f;
        }
    uint32_t *t = idx;
    for (int j = 0; j < GRID; ++j)
        for (int i = 0; i < GRID; ++i) {
            uint32_t a = (uint32_t)(j * (GRID + 1) + i), b = a + 1, c = a + GRID + 1, d = c + 1;
            *t++ = a, *t++ = c, *t++ = b, *t++ = b, *t++ = c, *t++ = d;
        }
}

/* Compressed copies of the grid's attributes in b; offsets and lengths for the JSON. */
typedef struct packed {
    size_t pos_at, pos_len, nrm_at, nrm_len, uv_at, uv_len, idx_at, idx_len;
} packed;

static void compress_grid(blob *b, packed *p, int index_mode_triangles)
{
    float pos[3 * GRID_V], nrm4[4 * GRID_V], uv[2 * GRID_V];
    uint32_t idx[GRID_I];
    grid(pos, nrm4, uv, idx);
    int8_t oct[4 * GRID_V];
    meshopt_encodeFilterOct(oct, GRID_V, 4, 8, nrm4);
    uint32_t expuv[2 * GRID_V];
    meshopt_encodeFilterExp(expuv, GRID_V, 8, 24, uv);
    unsigned char tmp[32768];
    meshopt_encodeVertexVersion(0); /* EXT_meshopt_compression's attribute bitstream is version 0 */
    meshopt_encodeIndexVersion(1);
    size_t n = meshopt_encodeVertexBuffer(tmp, sizeof tmp, pos, GRID_V, 12);
    assert_true(n > 0);
    p->pos_at = blob_add(b, tmp, n), p->pos_len = n;
    n = meshopt_encodeVertexBuffer(tmp, sizeof tmp, oct, GRID_V, 4);
    p->nrm_at = blob_add(b, tmp, n), p->nrm_len = n;
    n = meshopt_encodeVertexBuffer(tmp, sizeof tmp, expuv, GRID_V, 8);
    p->uv_at = blob_add(b, tmp, n), p->uv_len = n;
    n = index_mode_triangles ? meshopt_encodeIndexBuffer(tmp, sizeof tmp, idx, GRID_I)
                             : meshopt_encodeIndexSequence(tmp, sizeof tmp, idx, GRID_I);
    assert_true(n > 0);
    p->idx_at = blob_add(b, tmp, n), p->idx_len = n;
}

/* The JSON of a compressed grid: views 0-3 sit in buffer `fallback` (uncompressed layout:
 * positions 0, normals 324, UVs 648, u16 indices 1296) and decode from buffer 0. */
static void meshopt_json(char *json, size_t cap, const packed *p, const char *used, const char *buffers,
                         const char *index_mode, size_t pos_len_override)
{
    snprintf(json, cap,
             "{\"asset\":{\"version\":\"2.0\"},%s\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
             "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0,\"NORMAL\":1,\"TEXCOORD_0\":2},\"indices\":3}]}],"
             "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":%d,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,0.5,1]},"
             "{\"bufferView\":1,\"componentType\":5120,\"normalized\":true,\"count\":%d,\"type\":\"VEC3\"},"
             "{\"bufferView\":2,\"componentType\":5126,\"count\":%d,\"type\":\"VEC2\"},"
             "{\"bufferView\":3,\"componentType\":5123,\"count\":%d,\"type\":\"SCALAR\"}],"
             "\"bufferViews\":["
             "{\"buffer\":1,\"byteOffset\":0,\"byteLength\":%d,\"byteStride\":12,\"extensions\":{\"EXT_meshopt_compression\":"
             "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":%zu,\"byteStride\":12,\"count\":%d,\"mode\":\"ATTRIBUTES\"}}},"
             "{\"buffer\":1,\"byteOffset\":%d,\"byteLength\":%d,\"byteStride\":4,\"extensions\":{\"EXT_meshopt_compression\":"
             "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":%zu,\"byteStride\":4,\"count\":%d,\"mode\":\"ATTRIBUTES\",\"filter\":\"OCTAHEDRAL\"}}},"
             "{\"buffer\":1,\"byteOffset\":%d,\"byteLength\":%d,\"byteStride\":8,\"extensions\":{\"EXT_meshopt_compression\":"
             "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":%zu,\"byteStride\":8,\"count\":%d,\"mode\":\"ATTRIBUTES\",\"filter\":\"EXPONENTIAL\"}}},"
             "{\"buffer\":1,\"byteOffset\":%d,\"byteLength\":%d,\"extensions\":{\"EXT_meshopt_compression\":"
             "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":%zu,\"byteStride\":2,\"count\":%d,\"mode\":\"%s\"}}}],"
             "\"buffers\":[%s]}",
             used, GRID_V, GRID_V, GRID_V, GRID_I, 12 * GRID_V, p->pos_at,
             pos_len_override ? pos_len_override : p->pos_len, GRID_V, 12 * GRID_V, 4 * GRID_V, p->nrm_at, p->nrm_len,
             GRID_V, 16 * GRID_V, 8 * GRID_V, p->uv_at, p->uv_len, GRID_V, 24 * GRID_V, 2 * GRID_I, p->idx_at,
             p->idx_len, GRID_I, index_mode, buffers);
}

static void expect_grid(const mb_mesh *m)
{
    float pos[3 * GRID_V], nrm4[4 * GRID_V], uv[2 * GRID_V];
    uint32_t idx[GRID_I];
    grid(pos, nrm4, uv, idx);
    assert_int_equal(m->vertex_count, GRID_V);
    assert_int_equal(m->triangle_count, GRID_I / 3);
    assert_non_null(m->normals);
    assert_non_null(m->uvs);
    for (size_t v = 0; v < GRID_V; ++v)
        for (int c = 0; c < 3; ++c) {
            expect_close(m->positions[3 * v + (size_t)c], pos[3 * v + (size_t)c], 0, "position", v);
            expect_close(m->normals[3 * v + (size_t)c], nrm4[4 * v + (size_t)c], 0.02, "normal", v); /* 8-bit octahedral */
        }
    for (size_t k = 0; k < GRID_I; ++k) {
        assert_int_equal(m->indices[k], idx[k]);
        expect_close(m->uvs[2 * k], uv[2 * idx[k]], 1e-7, "uv corner", k);
        expect_close(m->uvs[2 * k + 1], uv[2 * idx[k] + 1], 1e-7, "uv corner", k);
    }
}

static void test_meshopt_glb_without_fallback_data(void **state)
{
    (void)state;
    const char *used = "\"extensionsUsed\":[\"EXT_meshopt_compression\",\"KHR_mesh_quantization\"],"
                       "\"extensionsRequired\":[\"EXT_meshopt_compression\",\"KHR_mesh_quantization\"],";
    const char *modes[2] = {"TRIANGLES", "INDICES"};
    for (int k = 0; k < 2; ++k) {
        blob b = {{0}, 0};
        packed p;
        compress_grid(&b, &p, k == 0);
        char buffers[256], json[8192];
        snprintf(buffers, sizeof buffers,
                 "{\"byteLength\":%zu},{\"byteLength\":%d,\"extensions\":{\"EXT_meshopt_compression\":{\"fallback\":true}}}",
                 b.size, 24 * GRID_V + 2 * GRID_I);
        meshopt_json(json, sizeof json, &p, used, buffers, modes[k], 0);
        mb_mesh m;
        load_ok(write_glb(k == 0 ? "meshopt.glb" : "meshopt_seq.glb", json, &b), 0, &m);
        expect_grid(&m);
        mb_mesh_free(&m);
    }
}

/* Not required, with the uncompressed data present in the fallback buffer (a .gltf with data
 * URIs): the same mesh. */
static void test_meshopt_gltf_with_fallback_data(void **state)
{
    (void)state;
    blob b = {{0}, 0};
    packed p;
    compress_grid(&b, &p, 1);
    float pos[3 * GRID_V], nrm4[4 * GRID_V], uv[2 * GRID_V];
    uint32_t idx[GRID_I];
    grid(pos, nrm4, uv, idx);
    blob f = {{0}, 0};
    int8_t oct[4 * GRID_V];
    meshopt_encodeFilterOct(oct, GRID_V, 4, 8, nrm4);
    uint16_t idx16[GRID_I];
    for (int i = 0; i < GRID_I; ++i)
        idx16[i] = (uint16_t)idx[i];
    blob_add(&f, pos, sizeof pos);
    blob_add(&f, oct, sizeof oct);
    blob_add(&f, uv, sizeof uv);
    blob_add(&f, idx16, sizeof idx16);
    char *b64c = base64(b.data, b.size), *b64f = base64(f.data, f.size);
    size_t cap = strlen(b64c) + strlen(b64f) + 256;
    char *buffers = malloc(cap), *json = malloc(cap + 8192);
    snprintf(buffers, cap,
             "{\"byteLength\":%zu,\"uri\":\"data:application/octet-stream;base64,%s\"},"
             "{\"byteLength\":%zu,\"uri\":\"data:application/octet-stream;base64,%s\"}",
             b.size, b64c, f.size, b64f);
    meshopt_json(json, cap + 8192, &p, "\"extensionsUsed\":[\"EXT_meshopt_compression\",\"KHR_mesh_quantization\"],",
                 buffers, "TRIANGLES", 0);
    const char *path = mb_test_write_text(mb_test_path("meshopt_fallback.gltf"), json);
    mb_mesh m;
    load_ok(path, 0, &m);
    expect_grid(&m);
    mb_mesh_free(&m);
    free(b64c), free(b64f), free(buffers), free(json);
}

/* A compressed stream cut short, and a view claiming more than the codecs can expand. */
static void test_meshopt_corrupt(void **state)
{
    (void)state;
    const char *used = "\"extensionsUsed\":[\"EXT_meshopt_compression\"],\"extensionsRequired\":[\"EXT_meshopt_compression\"],";
    blob b = {{0}, 0};
    packed p;
    compress_grid(&b, &p, 1);
    char buffers[256], json[8192];
    snprintf(buffers, sizeof buffers, "{\"byteLength\":%zu},{\"byteLength\":%d}", b.size, 24 * GRID_V + 2 * GRID_I);
    meshopt_json(json, sizeof json, &p, used, buffers, "TRIANGLES", p.pos_len / 2);
    expect_load_error(write_glb("meshopt_cut.glb", json, &b), 0, "bufferView 0: EXT_meshopt_compression data is corrupt");
    /* 4 MB from 40 bytes: refused before anything is allocated. */
    snprintf(json, sizeof json,
             "{\"asset\":{\"version\":\"2.0\"},%s\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
             "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
             "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,0]}],"
             "\"bufferViews\":[{\"buffer\":1,\"byteLength\":4000000,\"extensions\":{\"EXT_meshopt_compression\":"
             "{\"buffer\":0,\"byteLength\":40,\"byteStride\":4,\"count\":1000000,\"mode\":\"ATTRIBUTES\"}}}],"
             "\"buffers\":[{\"byteLength\":40},{\"byteLength\":4000000}]}",
             used);
    blob small = {{0}, 0};
    blob_add(&small, b.data, 40);
    expect_load_error(write_glb("meshopt_tiny.glb", json, &small), 0, "more than the codecs can expand");
    /* An index mode with a filter, and a mode that does not exist. */
    meshopt_json(json, sizeof json, &p, used, buffers, "TRIANGLES\",\"filter\":\"OCTAHEDRAL", 0);
    expect_load_error(write_glb("meshopt_filter.glb", json, &b), 0, "do not fit together");
    meshopt_json(json, sizeof json, &p, used, buffers, "ZIP", 0);
    expect_load_error(write_glb("meshopt_mode.glb", json, &b), 0, "mode \"ZIP\"");
}

/* ------------------------------------------------------------------ quantization and UV transforms */

/* gltfpack's output, as Duck_q has it: u16 positions dequantized by the node's scale and
 * translation, i8 normals, u16-normalized UVs in [0, 4095/65535] that the base-colour
 * texture's KHR_texture_transform scales back; a second primitive with i16-normalized
 * positions, byte UVs and a material without a transform. */
static void test_quantized_like_gltfpack(void **state)
{
    (void)state;
    const uint16_t qpos[12] = {0, 0, 0, 0, 1023, 0, 0, 0, 0, 1023, 512, 0}; /* stride 8: xyz + pad */
    const int8_t qnrm[12] = {0, 127, 0, 0, 90, 90, 0, 0, 0, 0, -127, 0};
    const uint16_t quv[6] = {0, 0, 4095, 0, 0, 4095};
    const int16_t spos[9] = {0, 0, 0, 32767, 0, 0, 0, -32767, 0};
    const int8_t suv[6] = {0, 0, 127, 0, 0, -127};
    blob b = {{0}, 0};
    size_t o0 = blob_add(&b, qpos, sizeof qpos), o1 = blob_add(&b, qnrm, sizeof qnrm), o2 = blob_add(&b, quv, sizeof quv),
           o3 = blob_add(&b, spos, sizeof spos), o4 = blob_add(&b, suv, sizeof suv);
    const double s = 0.002, t[3] = {-1, 0.5, 2};
    const double us = 65535.0 / 4095.0 * 0.75, vs = 65535.0 / 4095.0 * 0.5, uo = 0.125, vo = 0.25;
    char fmt[8192];
    snprintf(fmt, sizeof fmt,
             "{\"asset\":{\"version\":\"2.0\"},"
             "\"extensionsUsed\":[\"KHR_mesh_quantization\",\"KHR_texture_transform\"],"
             "\"extensionsRequired\":[\"KHR_mesh_quantization\",\"KHR_texture_transform\"],"
             "\"scenes\":[{\"nodes\":[0,1]}],"
             "\"nodes\":[{\"mesh\":0,\"scale\":[%.17g,%.17g,%.17g],\"translation\":[%g,%g,%g]},{\"mesh\":1}],"
             "\"materials\":[{\"name\":\"duck\",\"pbrMetallicRoughness\":{\"baseColorTexture\":{\"index\":0,"
             "\"extensions\":{\"KHR_texture_transform\":{\"offset\":[%.17g,%.17g],\"scale\":[%.17g,%.17g]}}}}},"
             "{\"name\":\"plain\"}],"
             "\"textures\":[{\"source\":0}],\"images\":[{\"uri\":\"DuckCM.png\"}],"
             "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0,\"NORMAL\":1,\"TEXCOORD_0\":2},\"material\":0}]},"
             "{\"primitives\":[{\"attributes\":{\"POSITION\":3,\"TEXCOORD_0\":4},\"material\":1}]}],"
             "\"accessors\":[{\"bufferView\":0,\"componentType\":5123,\"count\":3,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1023,1023,0]},"
             "{\"bufferView\":1,\"componentType\":5120,\"normalized\":true,\"count\":3,\"type\":\"VEC3\"},"
             "{\"bufferView\":2,\"componentType\":5123,\"normalized\":true,\"count\":3,\"type\":\"VEC2\"},"
             "{\"bufferView\":3,\"componentType\":5122,\"normalized\":true,\"count\":3,\"type\":\"VEC3\",\"min\":[0,-1,0],\"max\":[1,0,0]},"
             "{\"bufferView\":4,\"componentType\":5120,\"normalized\":true,\"count\":3,\"type\":\"VEC2\"}],"
             "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":24,\"byteStride\":8},"
             "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":12,\"byteStride\":4},"
             "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":12},{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":18},"
             "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":6}]," DATA_URI_BUFFER "}",
             s, s, s, t[0], t[1], t[2], uo, vo, us, vs, o0, o1, o2, o3, o4);
    mb_mesh m;
    load_ok(write_gltf("duck_q.gltf", fmt, &b), 0, &m);
    assert_int_equal(m.triangle_count, 2);
    assert_int_equal(m.vertex_count, 6);
    for (size_t v = 0; v < 3; ++v)
        for (int c = 0; c < 3; ++c)
            expect_close(m.positions[3 * v + (size_t)c], s * qpos[4 * v + (size_t)c] + t[c], 1e-12, "position", v);
    /* i8 normals: c / 127, renormalised; only the first primitive has them, so none are kept
     * (normals are kept when every primitive has them). */
    assert_null(m.normals);
    for (size_t k = 0; k < 3; ++k) {
        double u = quv[2 * k] / 65535.0, v = quv[2 * k + 1] / 65535.0;
        expect_close(m.uvs[2 * k], uo + us * u, 1e-6, "transformed uv", k);
        expect_close(m.uvs[2 * k + 1], vo + vs * v, 1e-6, "transformed uv", k);
        expect_close(m.positions[3 * (3 + k)], spos[3 * k] / 32767.0, 1e-12, "i16 position", k);
        expect_close(m.positions[3 * (3 + k) + 1], spos[3 * k + 1] / 32767.0, 1e-12, "i16 position", k);
        expect_close(m.uvs[6 + 2 * k], suv[2 * k] / 127.0, 1e-7, "i8 uv", k);
        expect_close(m.uvs[6 + 2 * k + 1], fmax(suv[2 * k + 1] / 127.0, -1.0), 1e-7, "i8 uv", k);
    }
    /* The full UV range comes back: 4095 maps to offset + 0.75 (u) and offset + 0.5 (v). */
    expect_close(m.uvs[2], uo + 0.75, 1e-6, "u of 4095", 1);
    assert_int_equal(m.material_count, 2);
    assert_int_equal(m.materials[0].uv_texture, MB_TEXTURE_BASE_COLOR);
    assert_true(m.materials[0].uv_transform_applied);
    assert_string_equal(mb_texture_slot_name(m.materials[0].uv_texture), "baseColorTexture");
    expect_close(m.materials[0].uv_transform[0], us, 1e-5, "transform", 0);
    expect_close(m.materials[0].uv_transform[5], vo, 0, "transform", 5);
    assert_int_equal(m.materials[1].uv_texture, MB_TEXTURE_NONE);
    assert_false(m.materials[1].uv_transform_applied);
    assert_int_equal(m.triangle_materials[0], 0);
    assert_int_equal(m.triangle_materials[1], 1);
    mb_mesh_free(&m);

    /* With normals on both primitives, the i8 normals come back unit length. */
    char *with_normals = strdup(fmt);
    char *at = strstr(with_normals, "{\"POSITION\":3,\"TEXCOORD_0\":4}");
    assert_non_null(at);
    memcpy(at, "{\"POSITION\":3,\"NORMAL\":1    }", strlen("{\"POSITION\":3,\"NORMAL\":1    }"));
    load_ok(write_gltf("duck_q_normals.gltf", with_normals, &b), 0, &m);
    assert_non_null(m.normals);
    const double r = 1 / sqrt(2.0);
    const double want[9] = {0, 1, 0, r, r, 0, 0, 0, -1};
    for (size_t i = 0; i < 9; ++i)
        expect_close(m.normals[i], want[i], 1e-6, "i8 normal component", i);
    mb_mesh_free(&m);
    free(with_normals);
}

/* A unit quad: UV set 0 is the unit square, set 1 half of it. */
static const float quad_pos[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
static const float quad_uv0[8] = {0, 0, 1, 0, 0, 1, 1, 1};
static const float quad_uv1[8] = {0, 0, 0.5f, 0, 0, 0.5f, 0.5f, 0.5f};
static const uint16_t quad_idx[6] = {0, 1, 2, 2, 1, 3};

/* Writes the quad as one mesh whose primitives all use its accessors (POSITION 0, TEXCOORD_0
 * 1, TEXCOORD_1 2, indices 3): `top` is inserted at the JSON's top level (materials...), and
 * primitive k gets material materials[k] (-1: none); count primitives in all. */
static const char *write_quad(const char *name, const char *top, const int *materials, int count)
{
    blob b = {{0}, 0};
    size_t op = blob_add(&b, quad_pos, sizeof quad_pos), o0 = blob_add(&b, quad_uv0, sizeof quad_uv0),
           o1 = blob_add(&b, quad_uv1, sizeof quad_uv1), oi = blob_add(&b, quad_idx, sizeof quad_idx);
    char prims[2048] = "";
    for (int k = 0; k < count; ++k) {
        size_t n = strlen(prims);
        snprintf(prims + n, sizeof prims - n, "%s{\"attributes\":{\"POSITION\":0,\"TEXCOORD_0\":1,\"TEXCOORD_1\":2},"
                 "\"indices\":3%s", k ? "," : "", materials[k] >= 0 ? ",\"material\":" : "}");
        n = strlen(prims);
        if (materials[k] >= 0)
            snprintf(prims + n, sizeof prims - n, "%d}", materials[k]);
    }
    char fmt[8192];
    snprintf(fmt, sizeof fmt,
             "{\"asset\":{\"version\":\"2.0\"},%s\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
             "\"meshes\":[{\"primitives\":[%s]}],"
             "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":4,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,0]},"
             "{\"bufferView\":1,\"componentType\":5126,\"count\":4,\"type\":\"VEC2\"},"
             "{\"bufferView\":2,\"componentType\":5126,\"count\":4,\"type\":\"VEC2\"},"
             "{\"bufferView\":3,\"componentType\":5123,\"count\":6,\"type\":\"SCALAR\"}],"
             "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":48},{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":32},"
             "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":32},{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":12}],"
             DATA_URI_BUFFER "}",
             top, prims, op, o0, o1, oi);
    return write_gltf(name, fmt, &b);
}

/* The quad drawn four times with four materials: the spec's example transform on the base
 * colour, a fallback to the normal texture, a base colour without a transform beside an
 * occlusion texture with one, and a transform whose texCoord override points at set 1. */
static void test_texture_transform_rules(void **state)
{
    (void)state;
    const int materials[4] = {0, 1, 2, 3};
    const char *path = write_quad("transforms.gltf",
             "\"extensionsUsed\":[\"KHR_texture_transform\"],\"materials\":["
             "{\"name\":\"spec_example\",\"pbrMetallicRoughness\":{\"baseColorTexture\":{\"index\":0,\"extensions\":"
             "{\"KHR_texture_transform\":{\"offset\":[0,1],\"rotation\":1.57079632679489662,\"scale\":[0.5,0.5]}}}}},"
             "{\"name\":\"normal_only\",\"normalTexture\":{\"index\":0,\"extensions\":"
             "{\"KHR_texture_transform\":{\"offset\":[0.25,0],\"scale\":[2,2]}}}},"
             "{\"name\":\"base_plain\",\"pbrMetallicRoughness\":{\"baseColorTexture\":{\"index\":0}},"
             "\"occlusionTexture\":{\"index\":0,\"extensions\":{\"KHR_texture_transform\":{\"scale\":[4,4]}}}},"
             "{\"name\":\"set1\",\"pbrMetallicRoughness\":{\"baseColorTexture\":{\"index\":0,\"texCoord\":0,\"extensions\":"
             "{\"KHR_texture_transform\":{\"offset\":[0.5,0.5],\"texCoord\":1}}}}}],"
             "\"textures\":[{\"source\":0}],\"images\":[{\"uri\":\"a.png\"}],",
             materials, 4);

    for (int set = 0; set < 2; ++set) {
        mb_mesh m;
        load_ok(path, set, &m);
        assert_int_equal(m.triangle_count, 8);
        assert_int_equal(m.vertex_count, 4); /* one vertex block: the UVs differ per corner only */
        const float *src = set ? quad_uv1 : quad_uv0;
        for (size_t t = 0; t < 8; ++t) {
            const uint32_t mat = m.triangle_materials[t];
            assert_int_equal(mat, t / 2);
            for (size_t c = 0; c < 3; ++c) {
                const uint32_t v = quad_idx[3 * (t % 2) + c];
                const double u = src[2 * v], w = src[2 * v + 1];
                double eu = u, ev = w;
                if (set == 0 && mat == 0) /* v-down counter-clockwise quarter turn: (u, v) -> (v/2, 1 - u/2) */
                    eu = 0.5 * w, ev = 1 - 0.5 * u;
                else if (set == 0 && mat == 1)
                    eu = 0.25 + 2 * u, ev = 2 * w;
                else if (set == 1 && mat == 3)
                    eu = u + 0.5, ev = w + 0.5;
                expect_close(m.uvs[6 * t + 2 * c], eu, 1e-6, "u of corner", 3 * t + c);
                expect_close(m.uvs[6 * t + 2 * c + 1], ev, 1e-6, "v of corner", 3 * t + c);
            }
        }
        /* The spec's example: the unit square lands on the image's lower-left quadrant. */
        if (set == 0)
            for (size_t k = 0; k < 6; ++k) {
                assert_true(m.uvs[k * 2] >= -1e-6 && m.uvs[k * 2] <= 0.5 + 1e-6);
                assert_true(m.uvs[k * 2 + 1] >= 0.5 - 1e-6 && m.uvs[k * 2 + 1] <= 1 + 1e-6);
            }
        const mb_texture_slot slots[4] = {MB_TEXTURE_BASE_COLOR, MB_TEXTURE_NORMAL, MB_TEXTURE_BASE_COLOR,
                                          MB_TEXTURE_BASE_COLOR};
        const int sets[4] = {0, 0, 0, 1};
        for (int k = 0; k < 4; ++k) {
            assert_int_equal(m.materials[k].uv_texture, slots[k]);
            assert_int_equal(m.materials[k].uv_texture_set, sets[k]);
            assert_int_equal(m.materials[k].uv_transform_applied, (set == 0 && k < 2) || (set == 1 && k == 3));
        }
        mb_mesh_free(&m);
    }
    /* UV set 2 does not exist: named. */
    expect_load_error(path, 2, "TEXCOORD_2");
}

/* A transform that is not two finite numbers is refused, naming the material. */
static void test_bad_texture_transform(void **state)
{
    (void)state;
    const char *bad[3] = {"\"offset\":[0]", "\"scale\":[1,\"x\"]", "\"rotation\":\"half\""};
    for (int k = 0; k < 3; ++k) {
        char ext[512], name[32];
        snprintf(ext, sizeof ext, "\"materials\":[{\"pbrMetallicRoughness\":{\"baseColorTexture\":{\"index\":0,"
                 "\"extensions\":{\"KHR_texture_transform\":{%s}}}}}],", bad[k]);
        snprintf(name, sizeof name, "bad_transform%d.gltf", k);
        expect_load_error(one_triangle(name, ext), 0, "material 0: baseColorTexture KHR_texture_transform");
    }
}

/* ------------------------------------------------------------------ materials and UV sets */

/* One mesh of two primitives with their own vertices and materials, drawn by two nodes: every
 * triangle keeps its material and the names survive, in the order the file lists them. */
static void test_two_materials_instanced(void **state)
{
    (void)state;
    const float pa[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0}, pb[12] = {2, 0, 0, 3, 0, 0, 2, 1, 0, 3, 1, 0};
    const uint16_t ib[6] = {0, 1, 2, 2, 1, 3};
    blob b = {{0}, 0};
    size_t oa = blob_add(&b, pa, sizeof pa), ob = blob_add(&b, pb, sizeof pb), oi = blob_add(&b, ib, sizeof ib);
    char fmt[4096];
    snprintf(fmt, sizeof fmt,
             "{\"asset\":{\"version\":\"2.0\"},\"scenes\":[{\"nodes\":[0,1]}],"
             "\"nodes\":[{\"mesh\":0},{\"mesh\":0,\"translation\":[0,0,4]}],"
             "\"materials\":[{\"name\":\"visor\"},{\"name\":\"shell\",\"pbrMetallicRoughness\":{\"metallicFactor\":0.25}}],"
             "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":1},\"indices\":2,\"material\":1},"
             "{\"attributes\":{\"POSITION\":0},\"material\":0}]}],"
             "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,0]},"
             "{\"bufferView\":1,\"componentType\":5126,\"count\":4,\"type\":\"VEC3\",\"min\":[2,0,0],\"max\":[3,1,0]},"
             "{\"bufferView\":2,\"componentType\":5123,\"count\":6,\"type\":\"SCALAR\"}],"
             "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":48},"
             "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":12}]," DATA_URI_BUFFER "}",
             oa, ob, oi);
    mb_mesh m;
    load_ok(write_gltf("two_materials.gltf", fmt, &b), 0, &m);
    assert_int_equal(m.triangle_count, 6);
    assert_int_equal(m.vertex_count, 14);
    assert_int_equal(m.material_count, 2);
    assert_string_equal(m.materials[0].name, "visor");
    assert_string_equal(m.materials[1].name, "shell");
    assert_float_equal(m.materials[1].metallic, 0.25f, 0);
    const uint32_t want[6] = {1, 1, 0, 1, 1, 0};
    for (size_t t = 0; t < 6; ++t) {
        assert_int_equal(m.triangle_materials[t], want[t]);
        /* shell triangles lie at x >= 2, visor triangles at x <= 1; the second instance at z = 4 */
        const double x = m.positions[3 * m.indices[3 * t]], z = m.positions[3 * m.indices[3 * t] + 2];
        assert_true(want[t] == 1 ? x >= 2 : x <= 1);
        assert_float_equal(z, t < 3 ? 0 : 4, 0);
    }
    /* Written back and read again, each triangle keeps its material's name. */
    mb_error err = {{0}};
    const char *again = mb_test_path("two_materials_again.glb");
    assert_int_equal(mb_mesh_save(again, &m, &err), MB_OK);
    mb_mesh r;
    load_ok(again, 0, &r);
    assert_int_equal(r.triangle_count, 6);
    size_t shell = 0;
    for (size_t t = 0; t < 6; ++t) {
        const char *name = r.materials[r.triangle_materials[t]].name;
        const double x = r.positions[3 * r.indices[3 * t]];
        assert_string_equal(name, x >= 2 ? "shell" : "visor");
        shell += strcmp(name, "shell") == 0;
    }
    assert_int_equal(shell, 4);
    mb_mesh_free(&r);
    mb_mesh_free(&m);
}

/* UV set 1 of a file that has one, and the formats that hold only one set. */
static void test_uv_set_selection(void **state)
{
    (void)state;
    const int no_material[1] = {-1};
    const char *path = write_quad("lightmap.gltf", "", no_material, 1);
    for (int set = 0; set < 2; ++set) {
        mb_mesh m;
        load_ok(path, set, &m);
        assert_null(m.materials);
        for (size_t k = 0; k < 6; ++k)
            for (int c = 0; c < 2; ++c)
                assert_float_equal(m.uvs[2 * k + (size_t)c], (set ? quad_uv1 : quad_uv0)[2 * quad_idx[k] + c], 0);
        mb_mesh_free(&m);
    }
    expect_load_error(path, 3, "has no UV set 3: no triangle primitive has a TEXCOORD_3 attribute");
    /* mb_gltf_load_mesh_info takes the same options. */
    mb_mesh m;
    mb_error err = {{0}};
    mb_load_options o = {.uv_set = 1};
    assert_int_equal(mb_gltf_load_mesh_info(path, &o, &m, NULL, &err), MB_OK);
    assert_float_equal(m.uvs[2], 0.5f, 0);
    mb_mesh_free(&m);
    o.uv_set = -1;
    assert_int_equal(mb_mesh_load(path, &o, &m, &err), MB_ERR_USAGE);
    const char *obj = mb_test_write_text(mb_test_path("one.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
                                                                  "f 1/1 2/2 3/3\n");
    expect_load_error(obj, 1, "has no UV set 1");
}

/* ------------------------------------------------------------------ bad input (issue 9) */

/* Files that are not files: empty, directories, FIFOs, for every format, through
 * mb_mesh_load and the glTF loader alone; none may block. */
static void test_not_regular_files(void **state)
{
    (void)state;
    const char *exts[6] = {"glb", "gltf", "obj", "ply", "stl", "off"};
    for (int k = 0; k < 6; ++k) {
        char name[64];
        snprintf(name, sizeof name, "empty.%s", exts[k]);
        expect_load_error(mb_test_write_file(mb_test_path(name), "", 0), 0, "is empty (0 bytes)");
        snprintf(name, sizeof name, "fifo.%s", exts[k]);
        const char *fifo = mb_test_path(name);
        assert_int_equal(mkfifo(fifo, 0600), 0);
        expect_load_error(fifo, 0, "is a FIFO");
        snprintf(name, sizeof name, "dir.%s", exts[k]);
        const char *dir = mb_test_path(name);
        assert_int_equal(mkdir(dir, 0700), 0);
        expect_load_error(dir, 0, "is a directory");
    }
    mb_mesh m;
    mb_error err = {{0}};
    assert_int_equal(mb_gltf_load_mesh(mb_test_path("fifo.glb"), &m, &err), MB_ERR_INPUT);
    assert_non_null(strstr(err.message, "is a FIFO"));
    assert_int_equal(mb_gltf_load_mesh(mb_test_path("dir.gltf"), &m, &err), MB_ERR_INPUT);
    assert_non_null(strstr(err.message, "is a directory"));
}

/* External buffers: missing, a directory, a FIFO, shorter than byteLength, a URL; a data URI
 * that is not base64. Each message is one line naming the glTF and the buffer's file. */
static void test_bad_external_buffers(void **state)
{
    (void)state;
    const char *shape =
        "{\"asset\":{\"version\":\"2.0\"},\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
        "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
        "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,0]}],"
        "\"bufferViews\":[{\"buffer\":0,\"byteLength\":36}],\"buffers\":[{\"byteLength\":36,\"uri\":\"%s\"}]}";
    const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    mb_test_write_file(mb_test_path("short.bin"), pos, 20);
    mb_test_write_file(mb_test_path("good%20name.bin"), pos, sizeof pos);
    mb_test_write_file(mb_test_path("good name.bin"), pos, sizeof pos);
    assert_int_equal(mkdir(mb_test_path("dir.bin"), 0700), 0);
    assert_int_equal(mkfifo(mb_test_path("fifo.bin"), 0600), 0);
    struct {
        const char *uri, *name, *also;
    } cases[] = {
        {"gone.bin", "gone.gltf", "buffer 0 file "},
        {"dir.bin", "bufdir.gltf", "dir.bin is a directory"},
        {"fifo.bin", "buffifo.gltf", "fifo.bin is a FIFO"},
        {"short.bin", "short.gltf", "short.bin has 20 bytes, fewer than its byteLength 36"},
        {"https://example.com/x.bin", "url.gltf", "not a relative file URI"},
        {"data:application/octet-stream,%00%01", "notb64.gltf", "not base64"},
        {"data:application/octet-stream;base64,AA!A", "badb64.gltf", "invalid base64"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        char json[2048];
        snprintf(json, sizeof json, shape, cases[i].uri);
        expect_load_error(mb_test_write_text(mb_test_path(cases[i].name), json), 0, cases[i].also);
    }
    char json[2048];
    snprintf(json, sizeof json, shape, "gone.bin");
    const char *gone = mb_test_write_text(mb_test_path("gone2.gltf"), json);
    char want[1200];
    snprintf(want, sizeof want, "%s: buffer 0 file %s is missing", gone, mb_test_path("gone.bin"));
    expect_load_error(gone, 0, want);
    /* A percent-encoded URI names the decoded file. */
    snprintf(json, sizeof json, shape, "good%20name.bin");
    mb_mesh m;
    load_ok(mb_test_write_text(mb_test_path("encoded.gltf"), json), 0, &m);
    assert_int_equal(m.triangle_count, 1);
    mb_mesh_free(&m);
}

/* GLB containers that lie about their sizes. */
static void test_bad_glb_containers(void **state)
{
    (void)state;
    const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    blob b = {{0}, 0};
    blob_add(&b, pos, sizeof pos);
    const char *json_fmt =
        "{\"asset\":{\"version\":\"2.0\"},\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
        "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
        "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,0]}],"
        "\"bufferViews\":[{\"buffer\":0,\"byteLength\":36}],\"buffers\":[{\"byteLength\":%d}]}";
    char json[2048];
    snprintf(json, sizeof json, json_fmt, 36);
    const char *path = write_glb("good.glb", json, &b);
    mb_mesh m;
    load_ok(path, 0, &m);
    mb_mesh_free(&m);
    size_t size;
    unsigned char *bytes = mb_test_read_file(path, &size);
    unsigned char *bad = malloc(size);
    struct {
        size_t at;
        uint32_t value;
        const char *also;
    } lies[] = {
        {4, 1, "container version 1"},
        {8, 0xFFFFFFF0u, "(truncated?)"},
        {8, 12, "less than the header"},
        {12, 0xFFFFFFF0u, "does not fit"},
        {16, 0x12345678u, "not JSON"},
        {0, 0, "runs past the end"}, /* the BIN chunk's length, patched below */
    };
    const size_t json_len = bytes[12] | (size_t)bytes[13] << 8;
    lies[5].at = 20 + json_len;
    lies[5].value = 4096;
    for (size_t i = 0; i < sizeof lies / sizeof lies[0]; ++i) {
        memcpy(bad, bytes, size);
        for (int k = 0; k < 4; ++k)
            bad[lies[i].at + (size_t)k] = (unsigned char)(lies[i].value >> (8 * k));
        expect_load_error(mb_test_write_file(mb_test_path("lie.glb"), bad, size), 0, lies[i].also);
    }
    /* buffer 0 claims more than the BIN chunk holds; a GLB without a BIN chunk. */
    snprintf(json, sizeof json, json_fmt, 40);
    expect_load_error(write_glb("long_buffer.glb", json, &b), 0, "the GLB's BIN chunk holds 36 bytes");
    expect_load_error(write_glb("no_bin.glb", json, NULL), 0, "which the file does not have");
    free(bad);
    free(bytes);
}

/* NaN and Inf in every attribute, also through a sparse substitution, and a node transform
 * that overflows: each is an error naming the attribute and element. */
static void test_not_finite_values(void **state)
{
    (void)state;
    const float nan = NAN, inf = INFINITY;
    float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0}, nrm[9] = {0, 0, 1, 0, 0, 1, 0, 0, 1};
    float uv[6] = {0, 0, 1, 0, 0, 1}, col[12] = {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1};
    const char *fmt =
        "{\"asset\":{\"version\":\"2.0\"},\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0%s}],"
        "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0,\"NORMAL\":1,\"TEXCOORD_0\":2,\"COLOR_0\":3}}]}],"
        "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,0]%s},"
        "{\"bufferView\":1,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
        "{\"bufferView\":2,\"componentType\":5126,\"count\":3,\"type\":\"VEC2\"},"
        "{\"bufferView\":3,\"componentType\":5126,\"count\":3,\"type\":\"VEC4\"}],"
        "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":36,\"byteLength\":36},"
        "{\"buffer\":0,\"byteOffset\":72,\"byteLength\":24},{\"buffer\":0,\"byteOffset\":96,\"byteLength\":48},"
        "{\"buffer\":0,\"byteOffset\":144,\"byteLength\":4},{\"buffer\":0,\"byteOffset\":148,\"byteLength\":12}],"
        DATA_URI_BUFFER "}";
    struct {
        float *array;
        size_t at;
        float value;
        const char *node, *sparse, *also;
    } cases[] = {
        {pos, 4, nan, "", "", "POSITION element 1 is not finite"},
        {nrm, 8, inf, "", "", "NORMAL element 2 is not finite"},
        {uv, 1, -inf, "", "", "TEXCOORD_0 element 0 is not finite"},
        {col, 6, nan, "", "", "COLOR_0 element 1 is not finite"},
        {NULL, 0, 0, "",
         ",\"sparse\":{\"count\":1,\"indices\":{\"bufferView\":4,\"componentType\":5125},\"values\":{\"bufferView\":5}}",
         "POSITION element 2 is not finite"},
        {NULL, 0, 0, ",\"scale\":[1e300,1e300,1e300],\"translation\":[1e308,0,0]", "", "non-finite"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        float p[9], n[9], u[6], c[12];
        memcpy(p, pos, sizeof p), memcpy(n, nrm, sizeof n), memcpy(u, uv, sizeof u), memcpy(c, col, sizeof c);
        float *arrays[4] = {p, n, u, c};
        const float *orig[4] = {pos, nrm, uv, col};
        for (int a = 0; a < 4; ++a)
            if (cases[i].array == orig[a])
                arrays[a][cases[i].at] = cases[i].value;
        if (i == 5)
            p[4] = 1e10f; /* 1e300 * 1e10 overflows */
        blob b = {{0}, 0};
        blob_add(&b, p, sizeof p), blob_add(&b, n, sizeof n), blob_add(&b, u, sizeof u), blob_add(&b, c, sizeof c);
        const uint32_t target = 2;
        const float value[3] = {nan, 0, 0};
        blob_add(&b, &target, 4), blob_add(&b, value, sizeof value);
        char json[4096], name[32];
        snprintf(json, sizeof json, fmt, cases[i].node, cases[i].sparse);
        snprintf(name, sizeof name, "nonfinite%zu.gltf", i);
        expect_load_error(write_gltf(name, json, &b), 0, cases[i].also);
    }
}

/* Counts of 2^32 and beyond, with and without data behind them; an index past the end of a
 * strip. */
static void test_huge_counts(void **state)
{
    (void)state;
    const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const uint8_t strip[4] = {0, 1, 2, 9};
    blob b = {{0}, 0};
    size_t op = blob_add(&b, pos, sizeof pos), os = blob_add(&b, strip, sizeof strip);
    const char *shape =
        "{\"asset\":{\"version\":\"2.0\"},\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
        "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1%s}]}],"
        "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":%s,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,0]%s},"
        "{\"bufferView\":1,\"componentType\":5121,\"count\":%s,\"type\":\"SCALAR\"}],"
        "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":4}],";
    struct {
        const char *mode, *pos_count, *sparse, *idx_count, *also;
    } cases[] = {
        {"", "4294967297", "", "3", "is too large"},
        {"", "4294967295", "", "3", "exceed bufferView 0"},
        {"", "3", "", "4294967296", "exceed bufferView 1"},
        {"", "3", ",\"sparse\":{\"count\":2147483647,\"indices\":{\"bufferView\":1,\"componentType\":5121},\"values\":{\"bufferView\":0}}",
         "3", "sparse"},
        {",\"mode\":5", "3", "", "4", "index 9 (element 3) out of range: 3 vertices"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        char part[4096], fmt[8192], name[32];
        snprintf(part, sizeof part, shape, cases[i].mode, cases[i].pos_count, cases[i].sparse, cases[i].idx_count, op, os);
        snprintf(fmt, sizeof fmt, "%s%s}", part, DATA_URI_TAIL);
        snprintf(name, sizeof name, "huge%zu.gltf", i);
        expect_load_error(write_gltf(name, fmt, &b), 0, cases[i].also);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_draco_is_named),
        cmocka_unit_test(test_other_required_extensions),
        cmocka_unit_test(test_meshopt_glb_without_fallback_data),
        cmocka_unit_test(test_meshopt_gltf_with_fallback_data),
        cmocka_unit_test(test_meshopt_corrupt),
        cmocka_unit_test(test_quantized_like_gltfpack),
        cmocka_unit_test(test_texture_transform_rules),
        cmocka_unit_test(test_bad_texture_transform),
        cmocka_unit_test(test_two_materials_instanced),
        cmocka_unit_test(test_uv_set_selection),
        cmocka_unit_test(test_not_regular_files),
        cmocka_unit_test(test_bad_external_buffers),
        cmocka_unit_test(test_bad_glb_containers),
        cmocka_unit_test(test_not_finite_values),
        cmocka_unit_test(test_huge_counts),
    };
    return cmocka_run_group_tests(tests, setup_dir, mb_test_scratch_teardown);
}
