/* pack_gltf.c - the engine-ready glTF export (pack/gltf_export.c) and the tangents it writes
 * (mesh/tangents.c). A cube built here shares its 8 corner vertices between faces but has a
 * six-chart UV atlas (one chart mirrored), so the export must split vertices at every seam;
 * two extra triangles have degenerate UVs (a point and a line in UV space). */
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
#include "mesh/gltf_tinygltf.h"
#include "mesh/tangents.h"
#include "test_util.h"

static int setup_dir(void **state)
{
    (void)state;
    return mb_test_scratch_dir("pack_gltf") ? 0 : -1;
}

#define CUBE_TRIS 12
#define MIRRORED_FACE 5
#define TRIS (CUBE_TRIS + 2)

/* Cube [-1,1]^3 with 8 shared vertices (vertex i has x = bit 0, y = bit 1, z = bit 2), faces
 * counter-clockwise from outside; face f's chart is cell (f % 3, f / 3) of a 3 x 2 atlas, face
 * MIRRORED_FACE mirrored in u. Then two triangles off the cube with degenerate UVs. */
static void build_cube(mb_mesh *m, int with_normals)
{
    static const int quads[6][4] = {{1, 3, 7, 5}, {0, 4, 6, 2}, {2, 6, 7, 3},
                                    {0, 1, 5, 4}, {4, 5, 7, 6}, {0, 2, 3, 1}};
    mb_error err = {{0}};
    const size_t nv = 8 + 6;
    assert_int_equal(mb_mesh_alloc(m, nv, TRIS, with_normals, 0, 1, &err), MB_OK);
    for (int i = 0; i < 8; ++i)
        for (int a = 0; a < 3; ++a)
            m->positions[3 * i + a] = (i >> a & 1) ? 1.0 : -1.0;
    const double extra[6][3] = {{3, 0, 0}, {4, 0, 0}, {3, 1, 0}, {3, 0, 1}, {4, 0, 1}, {3, 1, 1}};
    for (int i = 0; i < 6; ++i)
        for (int a = 0; a < 3; ++a)
            m->positions[3 * (8 + i) + a] = extra[i][a];
    for (int f = 0; f < 6; ++f) {
        float u0 = (float)(f % 3) / 3 + 0.02f, u1 = (float)(f % 3 + 1) / 3 - 0.02f;
        float v0 = (float)(f / 3) / 2 + 0.02f, v1 = (float)(f / 3 + 1) / 2 - 0.02f;
        if (f == MIRRORED_FACE) {
            float t = u0;
            u0 = u1, u1 = t;
        }
        /* Quad corners a, b, c, d: image bottom-left, bottom-right, top-right, top-left
         * (glTF's v grows downward, so "bottom" is v1). */
        const float quv[4][2] = {{u0, v1}, {u1, v1}, {u1, v0}, {u0, v0}};
        const int tri[2][3] = {{0, 1, 2}, {0, 2, 3}};
        for (int t = 0; t < 2; ++t)
            for (int k = 0; k < 3; ++k) {
                size_t c = 3 * (size_t)(2 * f + t) + (size_t)k;
                m->indices[c] = (uint32_t)quads[f][tri[t][k]];
                m->uvs[2 * c] = quv[tri[t][k]][0];
                m->uvs[2 * c + 1] = quv[tri[t][k]][1];
            }
    }
    for (int t = 0; t < 2; ++t)
        for (int k = 0; k < 3; ++k) {
            size_t c = 3 * (size_t)(CUBE_TRIS + t) + (size_t)k;
            m->indices[c] = (uint32_t)(8 + 3 * t + k);
            m->uvs[2 * c] = t == 0 ? 0.95f : 0.9f + 0.05f * (float)k; /* a point; a line */
            m->uvs[2 * c + 1] = t == 0 ? 0.95f : 0.9f + 0.05f * (float)k;
        }
    if (with_normals)
        for (size_t v = 0; v < nv; ++v) {
            const double *p = m->positions + 3 * v;
            double l = v < 8 ? sqrt(3.0) : 1;
            for (int a = 0; a < 3; ++a)
                m->normals[3 * v + (size_t)a] = v < 8 ? (float)(p[a] / l) : (a == 2 ? 1.0f : 0.0f);
        }
}

static double dot3(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/* Export, load back: same triangles, same per-corner positions and UVs, vertices split at the
 * seams (8 shared cube vertices become 24), unit outward normals. Both .gltf and .glb. */
static void test_export_roundtrip(void **state)
{
    (void)state;
    mb_mesh cube;
    build_cube(&cube, 0);
    mb_error err = {{0}};
    const char *names[2] = {"model.gltf", "model.glb"};
    for (int k = 0; k < 2; ++k) {
        mb_gltf_export_options o = {0};
        o.binary = k;
        const char *path = mb_test_path(names[k]);
        remove(path);
        mb_result r = mb_gltf_export(path, &cube, &o, &err);
        if (r != MB_OK)
            fail_msg("export failed: %s", err.message);
        mb_mesh back;
        r = mb_gltf_load_mesh(path, &back, &err);
        if (r != MB_OK)
            fail_msg("load failed: %s", err.message);
        assert_int_equal(back.triangle_count, cube.triangle_count);
        /* 6 faces x 4 chart corners + 2 x 3 for the off-cube triangles. */
        assert_int_equal(back.vertex_count, 24 + 6);
        assert_non_null(back.normals);
        assert_non_null(back.uvs);
        for (size_t c = 0; c < 3 * cube.triangle_count; ++c) {
            const double *p = cube.positions + 3 * (size_t)cube.indices[c];
            const double *q = back.positions + 3 * (size_t)back.indices[c];
            for (int a = 0; a < 3; ++a)
                assert_float_equal(q[a], p[a], 0);
            assert_float_equal(back.uvs[2 * c], cube.uvs[2 * c], 0);
            assert_float_equal(back.uvs[2 * c + 1], cube.uvs[2 * c + 1], 0);
            const float *n = back.normals + 3 * (size_t)back.indices[c];
            double nd[3] = {n[0], n[1], n[2]};
            assert_float_equal(dot3(nd, nd), 1.0, 1e-6);
            if (c < 3 * CUBE_TRIS)
                assert_true(dot3(nd, p) > 0.5); /* welded cube normals point outward */
        }
        /* One material, no source material or colour leaks through. */
        assert_int_equal(back.material_count, 1);
        assert_string_equal(back.materials[0].name, "maskbake");
        assert_float_equal(back.materials[0].metallic, 1.0f, 0);
        assert_float_equal(back.materials[0].roughness, 1.0f, 0);
        assert_null(back.colors);
        mb_mesh_free(&back);
    }
    /* The .gltf names its .bin and the images by relative URIs, and says who wrote it. */
    struct stat st;
    assert_int_equal(stat(mb_test_path("model.bin"), &st), 0);
    char *json = (char *)mb_test_read_file(mb_test_path("model.gltf"), NULL);
    const char *must[] = {"\"model.bin\"", "\"orm.png\"", "\"hdrp_mask_map\"", "\"mask.png\"", "maskbake 0.1.0",
                          "\"TANGENT\"", "\"NORMAL\"", "\"TEXCOORD_0\"", "\"occlusionTexture\"",
                          "\"metallicRoughnessTexture\"", "\"scenes\"", "\"target\""};
    for (size_t i = 0; i < sizeof must / sizeof must[0]; ++i)
        if (!strstr(json, must[i]))
            fail_msg("model.gltf lacks %s", must[i]);
    assert_null(strstr(json, mb_test_scratch())); /* no absolute path anywhere */
    free(json);
    assert_int_equal(mb_test_temp_files(mb_test_scratch()), 0);
    mb_mesh_free(&cube);
}

/* Options: custom URIs and material name; the mesh's own normals are used when present. */
static void test_export_options(void **state)
{
    (void)state;
    mb_mesh cube;
    build_cube(&cube, 1);
    mb_error err = {{0}};
    mb_gltf_export_options o = {0};
    o.orm_uri = "textures/rock_orm.png";
    o.mask_uri = "textures/rock_mask.png";
    o.material_name = "rock";
    const char *path = mb_test_path("options.gltf");
    assert_int_equal(mb_gltf_export(path, &cube, &o, &err), MB_OK);
    char *json = (char *)mb_test_read_file(path, NULL);
    assert_non_null(strstr(json, "\"textures/rock_orm.png\""));
    assert_non_null(strstr(json, "\"textures/rock_mask.png\""));
    assert_non_null(strstr(json, "\"options.bin\""));
    free(json);
    mb_mesh back;
    assert_int_equal(mb_gltf_load_mesh(path, &back, &err), MB_OK);
    assert_string_equal(back.materials[0].name, "rock");
    for (size_t c = 0; c < 3 * back.triangle_count; ++c) {
        const float *n = back.normals + 3 * (size_t)back.indices[c];
        const float *s = cube.normals + 3 * (size_t)cube.indices[c];
        for (int a = 0; a < 3; ++a)
            assert_float_equal(n[a], s[a], 1e-6);
    }
    mb_mesh_free(&back);

    /* Errors: no UVs, an absolute or scheme URI, a binary export on a .gltf name. */
    o.orm_uri = "/abs/orm.png";
    assert_int_equal(mb_gltf_export(mb_test_path("bad1.gltf"), &cube, &o, &err), MB_ERR_USAGE);
    o.orm_uri = "file:orm.png";
    assert_int_equal(mb_gltf_export(mb_test_path("bad2.gltf"), &cube, &o, &err), MB_ERR_USAGE);
    o.orm_uri = NULL;
    o.binary = 1;
    assert_int_equal(mb_gltf_export(mb_test_path("bad3.gltf"), &cube, &o, &err), MB_ERR_USAGE);
    assert_non_null(strstr(err.message, "bad3.gltf"));
    o.binary = 0;
    free(cube.uvs);
    cube.uvs = NULL;
    assert_int_equal(mb_gltf_export(mb_test_path("bad4.gltf"), &cube, &o, &err), MB_ERR_INPUT);
    assert_non_null(strstr(err.message, "bad4.gltf"));
    struct stat st;
    for (int i = 1; i <= 4; ++i) {
        char name[32];
        snprintf(name, sizeof name, "bad%d.gltf", i);
        assert_int_not_equal(stat(mb_test_path(name), &st), 0);
    }
    assert_int_equal(mb_test_temp_files(mb_test_scratch()), 0);
    mb_mesh_free(&cube);
}

/* dP/du and dP/d(-v) of triangle t (glTF v grows downward; normal maps are +Y up). */
static int triangle_uv_derivatives(const mb_mesh *m, size_t t, double dpdu[3], double dpdv_up[3])
{
    const double *p0 = m->positions + 3 * (size_t)m->indices[3 * t];
    const double *p1 = m->positions + 3 * (size_t)m->indices[3 * t + 1];
    const double *p2 = m->positions + 3 * (size_t)m->indices[3 * t + 2];
    const float *uv = m->uvs + 6 * t;
    double s1 = uv[2] - uv[0], t1 = -(uv[3] - uv[1]), s2 = uv[4] - uv[0], t2 = -(uv[5] - uv[1]);
    double det = s1 * t2 - s2 * t1;
    if (fabs(det) < 1e-12)
        return 0;
    for (int a = 0; a < 3; ++a) {
        double e1 = p1[a] - p0[a], e2 = p2[a] - p0[a];
        dpdu[a] = (t2 * e1 - t1 * e2) / det;
        dpdv_up[a] = (s1 * e2 - s2 * e1) / det;
    }
    return 1;
}

/* Tangents: unit, orthogonal to the normal, w = +-1 (-1 exactly on the mirrored chart),
 * along dP/du with the bitangent cross(n, t) w along dP/d(-v); no NaN on degenerate UVs;
 * corners sharing position, normal and UV share their tangent. */
static void test_tangents(void **state)
{
    (void)state;
    mb_mesh cube;
    build_cube(&cube, 0);
    /* Hard-edged corner normals: each face's own. */
    float *normals = malloc(9 * TRIS * sizeof *normals), *tan = malloc(12 * TRIS * sizeof *tan);
    for (size_t t = 0; t < TRIS; ++t) {
        const double *p0 = cube.positions + 3 * (size_t)cube.indices[3 * t];
        const double *p1 = cube.positions + 3 * (size_t)cube.indices[3 * t + 1];
        const double *p2 = cube.positions + 3 * (size_t)cube.indices[3 * t + 2];
        double e1[3], e2[3], n[3];
        for (int a = 0; a < 3; ++a)
            e1[a] = p1[a] - p0[a], e2[a] = p2[a] - p0[a];
        n[0] = e1[1] * e2[2] - e1[2] * e2[1];
        n[1] = e1[2] * e2[0] - e1[0] * e2[2];
        n[2] = e1[0] * e2[1] - e1[1] * e2[0];
        double l = sqrt(dot3(n, n));
        for (int k = 0; k < 3; ++k)
            for (int a = 0; a < 3; ++a)
                normals[9 * t + 3 * (size_t)k + (size_t)a] = (float)(n[a] / l);
    }
    mb_error err = {{0}};
    assert_int_equal(mb_mesh_corner_tangents(&cube, normals, tan, &err), MB_OK);
    for (size_t c = 0; c < 3 * TRIS; ++c) {
        const float *t4 = tan + 4 * c;
        double t[3] = {t4[0], t4[1], t4[2]}, n[3] = {normals[3 * c], normals[3 * c + 1], normals[3 * c + 2]};
        for (int a = 0; a < 4; ++a)
            assert_true(isfinite(t4[a]));
        assert_float_equal(dot3(t, t), 1.0, 1e-6);
        assert_float_equal(dot3(t, n), 0.0, 1e-6);
        assert_true(t4[3] == 1.0f || t4[3] == -1.0f);
        size_t tri = c / 3;
        double dpdu[3], dpdv[3];
        if (tri < CUBE_TRIS) {
            assert_true(triangle_uv_derivatives(&cube, tri, dpdu, dpdv));
            double b[3] = {n[1] * t[2] - n[2] * t[1], n[2] * t[0] - n[0] * t[2], n[0] * t[1] - n[1] * t[0]};
            for (int a = 0; a < 3; ++a)
                b[a] *= t4[3];
            /* Planar charts: exactly the normalised derivatives. */
            double lu = sqrt(dot3(dpdu, dpdu)), lv = sqrt(dot3(dpdv, dpdv));
            assert_float_equal(dot3(t, dpdu) / lu, 1.0, 1e-5);
            assert_float_equal(dot3(b, dpdv) / lv, 1.0, 1e-5);
            if (t4[3] != (tri / 2 == MIRRORED_FACE ? -1.0f : 1.0f))
                fail_msg("corner %zu (face %zu): w = %g", c, tri / 2, t4[3]);
        } else {
            assert_false(triangle_uv_derivatives(&cube, tri, dpdu, dpdv));
        }
    }
    /* Triangles (a b c) and (a c d) of a face share corners a and c. */
    for (int f = 0; f < 6; ++f) {
        size_t t0 = 2 * (size_t)f, t1 = t0 + 1;
        assert_memory_equal(tan + 4 * (3 * t0), tan + 4 * (3 * t1), 4 * sizeof(float));
        assert_memory_equal(tan + 4 * (3 * t0 + 2), tan + 4 * (3 * t1 + 1), 4 * sizeof(float));
    }
    /* Same inputs, same bits. */
    float *again = malloc(12 * TRIS * sizeof *again);
    assert_int_equal(mb_mesh_corner_tangents(&cube, normals, again, &err), MB_OK);
    assert_memory_equal(tan, again, 12 * TRIS * sizeof *tan);
    /* Without UVs it is a usage error, not a crash. */
    float *uvs = cube.uvs;
    cube.uvs = NULL;
    assert_int_equal(mb_mesh_corner_tangents(&cube, normals, tan, &err), MB_ERR_USAGE);
    cube.uvs = uvs;
    free(again);
    free(normals);
    free(tan);
    mb_mesh_free(&cube);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_export_roundtrip),
        cmocka_unit_test(test_export_options),
        cmocka_unit_test(test_tangents),
    };
    return cmocka_run_group_tests(tests, setup_dir, mb_test_scratch_teardown);
}
