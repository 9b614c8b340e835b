/* mesh_analysis.c - the mesh model (alloc, copy, transform, validate) and mesh analysis (stats,
 * welded and unwelded normals) on meshes built here with known answers. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "maskbake.h"

/* Cube [-1, 1]^3 with hard edges: 6 faces x 4 own vertices (24), 12 triangles, outward CCW. */
static void make_split_cube(mb_mesh *m, int with_uvs)
{
    mb_error err;
    assert_int_equal(mb_mesh_alloc(m, 24, 12, 1, 0, with_uvs, &err), MB_OK);
    for (int f = 0; f < 6; ++f) {
        int axis = f / 2;
        double s = (f % 2) ? 1.0 : -1.0;
        int u = (axis + 1) % 3, v = (axis + 2) % 3;
        /* corners in CCW order seen from outside: (u,v) = (-,-), (+,-), (+,+), (-,+) for s=+1 */
        const double cu[4] = {-1, 1, 1, -1}, cv[4] = {-1, -1, 1, 1};
        for (int k = 0; k < 4; ++k) {
            double *p = m->positions + 3 * (4 * f + k);
            p[axis] = s;
            p[u] = cu[k];
            p[v] = s > 0 ? cv[k] : -cv[k];
            float *n = m->normals + 3 * (4 * f + k);
            n[axis] = (float)s;
        }
        uint32_t b = (uint32_t)(4 * f);
        const uint32_t idx[6] = {b, b + 1, b + 2, b, b + 2, b + 3};
        memcpy(m->indices + 6 * f, idx, sizeof idx);
        if (with_uvs)
            for (int t = 0; t < 2; ++t)
                for (int j = 0; j < 3; ++j) {
                    uint32_t k = idx[3 * t + j] - b;
                    float *uv = m->uvs + 6 * (2 * f + t) + 2 * j;
                    uv[0] = (float)(f % 3) / 3.0f + 0.3f * (float)(cu[k] > 0);
                    uv[1] = (float)(f / 3) / 2.0f + 0.4f * (float)(cv[k] > 0);
                }
    }
}

static void test_split_cube_is_outward(void **state)
{
    (void)state;
    mb_mesh m;
    make_split_cube(&m, 0);
    /* sanity of the fixture itself: every triangle's geometric normal agrees with its face normal */
    for (size_t t = 0; t < m.triangle_count; ++t) {
        const double *a = m.positions + 3 * m.indices[3 * t], *b = m.positions + 3 * m.indices[3 * t + 1],
                     *c = m.positions + 3 * m.indices[3 * t + 2];
        double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
        const float *fn = m.normals + 3 * m.indices[3 * t];
        assert_true(n[0] * fn[0] + n[1] * fn[1] + n[2] * fn[2] > 0);
    }
    mb_mesh_free(&m);
}

static void test_welded_normals_cube(void **state)
{
    (void)state;
    mb_mesh m;
    make_split_cube(&m, 1);
    float *welded = malloc(3 * m.vertex_count * sizeof(float));
    float *plain = malloc(3 * m.vertex_count * sizeof(float));
    mb_error err;
    assert_int_equal(mb_mesh_welded_normals(&m, welded, &err), MB_OK);
    assert_int_equal(mb_mesh_vertex_normals(&m, plain, &err), MB_OK);
    const float inv_sqrt3 = 0.57735026918962576f;
    for (size_t v = 0; v < m.vertex_count; ++v) {
        const double *p = m.positions + 3 * v;
        /* welded: the three faces at a corner meet at right angles, equal weights: the diagonal */
        for (int c = 0; c < 3; ++c)
            assert_float_equal(welded[3 * v + c], (float)p[c] * inv_sqrt3, 1e-6f);
        /* unwelded: each vertex only sees its own face */
        for (int c = 0; c < 3; ++c)
            assert_float_equal(plain[3 * v + c], m.normals[3 * v + c], 1e-6f);
    }
    /* every copy of a corner position got bit-identical normals */
    for (size_t a = 0; a < m.vertex_count; ++a)
        for (size_t b = 0; b < m.vertex_count; ++b)
            if (!memcmp(m.positions + 3 * a, m.positions + 3 * b, 3 * sizeof(double)))
                assert_memory_equal(welded + 3 * a, welded + 3 * b, 3 * sizeof(float));
    free(welded);
    free(plain);
    mb_mesh_free(&m);
}

/* Angle weighting: a vertex shared by one big and one small angle weighs them by angle, not
 * by area or count. Fan of 3 triangles in the y=0 plane and one folded up at 90 degrees. */
static void test_normals_angle_weighted(void **state)
{
    (void)state;
    mb_mesh m;
    mb_error err;
    /* vertex 0 at the origin; triangle A (angle 90 deg at 0) in the XZ plane facing +Y;
     * triangle B (angle 45 deg at 0) in the XY plane facing +Z. */
    assert_int_equal(mb_mesh_alloc(&m, 5, 2, 0, 0, 0, &err), MB_OK);
    const double p[15] = {0, 0, 0, 0, 0, 1, 1, 0, 0, 1, 0, 0, 1, 1, 0};
    const uint32_t idx[6] = {0, 1, 2, 0, 3, 4};
    memcpy(m.positions, p, sizeof p);
    memcpy(m.indices, idx, sizeof idx);
    float n[15];
    assert_int_equal(mb_mesh_vertex_normals(&m, n, &err), MB_OK);
    /* weights pi/2 (+Y) and pi/4 (+Z): direction (0, 2, 1)/sqrt(5) */
    assert_float_equal(n[0], 0.0f, 1e-6f);
    assert_float_equal(n[1], 2.0f / sqrtf(5.0f), 1e-6f);
    assert_float_equal(n[2], 1.0f / sqrtf(5.0f), 1e-6f);
    mb_mesh_free(&m);
}

static void test_stats_cube(void **state)
{
    (void)state;
    mb_mesh m;
    make_split_cube(&m, 1);
    mb_mesh_stats s;
    mb_error err;
    assert_int_equal(mb_mesh_compute_stats(&m, &s, &err), MB_OK);
    assert_int_equal(s.triangles, 12);
    assert_int_equal(s.vertices, 24);
    for (int c = 0; c < 3; ++c) {
        assert_float_equal(s.bbox_min[c], -1.0, 0.0);
        assert_float_equal(s.bbox_max[c], 1.0, 0.0);
    }
    assert_float_equal(s.bbox_diagonal, 2.0 * sqrt(3.0), 1e-12);
    assert_true(s.has_uv && s.has_normals && !s.has_colors);
    assert_float_equal(s.uv_min[0], 0.0f, 0.0f);
    assert_float_equal(s.uv_min[1], 0.0f, 0.0f);
    assert_float_equal(s.uv_max[0], 2.0f / 3.0f + 0.3f, 1e-6f);
    assert_float_equal(s.uv_max[1], 0.5f + 0.4f, 1e-6f);
    assert_int_equal(s.degenerate_triangles, 0);
    assert_int_equal(s.degenerate_uv_triangles, 0);
    /* split vertices weld by position: a closed surface */
    assert_int_equal(s.boundary_edges, 0);
    assert_int_equal(s.nonmanifold_edges, 0);
    mb_mesh_free(&m);
}

/* Adds a collinear (zero-area) triangle at new, unique positions and a triangle with zero UV area. */
static void test_stats_degenerate(void **state)
{
    (void)state;
    mb_mesh cube, m;
    make_split_cube(&cube, 1);
    mb_error err;
    assert_int_equal(mb_mesh_alloc(&m, 27, 14, 1, 0, 1, &err), MB_OK);
    memcpy(m.positions, cube.positions, 24 * 3 * sizeof(double));
    memcpy(m.normals, cube.normals, 24 * 3 * sizeof(float));
    memcpy(m.indices, cube.indices, 12 * 3 * sizeof(uint32_t));
    memcpy(m.uvs, cube.uvs, 12 * 6 * sizeof(float));
    const double line[9] = {3, 3, 3, 4, 4, 4, 5, 5, 5};
    memcpy(m.positions + 72, line, sizeof line);
    const uint32_t extra[6] = {24, 25, 26, 0, 1, 2};
    memcpy(m.indices + 36, extra, sizeof extra);
    const float uv_extra[12] = {0, 0, 1, 0, 0, 1, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f};
    memcpy(m.uvs + 72, uv_extra, sizeof uv_extra);
    mb_mesh_stats s;
    assert_int_equal(mb_mesh_compute_stats(&m, &s, &err), MB_OK);
    assert_int_equal(s.degenerate_triangles, 1);
    assert_int_equal(s.degenerate_uv_triangles, 1);
    /* the extra copy of a cube triangle makes its three edges non-manifold */
    assert_int_equal(s.nonmanifold_edges, 3);

    float *n = malloc(3 * m.vertex_count * sizeof(float));
    assert_int_equal(mb_mesh_welded_normals(&m, n, &err), MB_OK);
    for (int v = 24; v < 27; ++v) {
        assert_float_equal(n[3 * v + 0], 0.0f, 0.0f);
        assert_float_equal(n[3 * v + 1], 1.0f, 0.0f);
        assert_float_equal(n[3 * v + 2], 0.0f, 0.0f);
    }
    free(n);
    mb_mesh_free(&m);
    mb_mesh_free(&cube);
}

static void test_stats_open_and_nonmanifold(void **state)
{
    (void)state;
    mb_mesh m;
    mb_error err;
    /* Square of two triangles plus a third on the diagonal (0-2): the diagonal is non-manifold. */
    assert_int_equal(mb_mesh_alloc(&m, 5, 3, 0, 0, 0, &err), MB_OK);
    const double p[15] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0.5, 0.5, 1};
    const uint32_t idx[9] = {0, 1, 2, 0, 2, 3, 0, 2, 4};
    memcpy(m.positions, p, sizeof p);
    memcpy(m.indices, idx, sizeof idx);
    mb_mesh_stats s;
    assert_int_equal(mb_mesh_compute_stats(&m, &s, &err), MB_OK);
    assert_int_equal(s.boundary_edges, 4 + 2);
    assert_int_equal(s.nonmanifold_edges, 1);
    assert_false(s.has_uv);
    assert_float_equal(s.uv_max[0], 0.0f, 0.0f);

    /* -0.0 and +0.0 are one position: a split copy of vertex 0 at (-0, 0, -0) still welds. */
    m.triangle_count = 2;
    m.positions[3 * 4 + 0] = -0.0;
    m.positions[3 * 4 + 1] = 0.0;
    m.positions[3 * 4 + 2] = -0.0;
    m.indices[3] = 4; /* second triangle uses the copy */
    assert_int_equal(mb_mesh_compute_stats(&m, &s, &err), MB_OK);
    assert_int_equal(s.boundary_edges, 4);
    mb_mesh_free(&m);
}

/* ------------------------------------------------------------------ the model */

static void test_alloc_copy_free(void **state)
{
    (void)state;
    mb_mesh m, c;
    mb_error err;
    assert_int_equal(mb_mesh_alloc(&m, 3, 1, 0, 1, 0, &err), MB_OK);
    assert_non_null(m.positions);
    assert_non_null(m.indices);
    assert_non_null(m.colors);
    assert_null(m.normals);
    assert_null(m.uvs);
    assert_null(m.materials);
    m.positions[4] = 2.5;
    m.indices[2] = 2;
    m.polygons_split = 7;
    m.material_count = 1;
    m.materials = calloc(1, sizeof(mb_material));
    strcpy(m.materials[0].name, "steel");
    m.triangle_materials = calloc(1, sizeof(uint32_t));
    assert_int_equal(mb_mesh_copy(&m, &c, &err), MB_OK);
    assert_ptr_not_equal(c.positions, m.positions);
    assert_float_equal(c.positions[4], 2.5, 0.0);
    assert_int_equal(c.indices[2], 2);
    assert_int_equal(c.polygons_split, 7);
    assert_string_equal(c.materials[0].name, "steel");
    assert_non_null(c.triangle_materials);
    assert_null(c.uvs);
    m.positions[4] = 9.0;
    assert_float_equal(c.positions[4], 2.5, 0.0);
    mb_mesh_free(&m);
    mb_mesh_free(&c);
    static const mb_mesh zero;
    assert_memory_equal(&m, &zero, sizeof zero);
    mb_mesh_free(&m); /* safe on a zeroed mesh */

    /* absurd counts fail cleanly */
    assert_int_equal(mb_mesh_alloc(&m, SIZE_MAX / 2, 1, 0, 0, 0, &err), MB_ERR_NOMEM);
    assert_memory_equal(&m, &zero, sizeof zero);
}

static void test_transform(void **state)
{
    (void)state;
    mb_mesh m;
    mb_error err;
    assert_int_equal(mb_mesh_alloc(&m, 1, 1, 1, 0, 0, &err), MB_OK);
    m.positions[0] = 1;
    m.positions[1] = 2;
    m.positions[2] = 3;
    m.normals[0] = 1;
    /* 90 degrees about Z: x -> y, y -> -x */
    const double R[9] = {0, -1, 0, 1, 0, 0, 0, 0, 1};
    const double t[3] = {10, 20, 30};
    mb_mesh_transform(&m, 2.0, R, t);
    assert_float_equal(m.positions[0], 2 * -2 + 10, 1e-12);
    assert_float_equal(m.positions[1], 2 * 1 + 20, 1e-12);
    assert_float_equal(m.positions[2], 2 * 3 + 30, 1e-12);
    assert_float_equal(m.normals[0], 0.0f, 1e-7f);
    assert_float_equal(m.normals[1], 1.0f, 1e-7f);
    /* a mirroring scale turns the normal around; identity rotation and no translation */
    mb_mesh_transform(&m, -1.0, NULL, NULL);
    assert_float_equal(m.positions[0], -6, 1e-12);
    assert_float_equal(m.normals[1], -1.0f, 1e-7f);
    mb_mesh_free(&m);
}

static void test_validate(void **state)
{
    (void)state;
    mb_mesh m;
    mb_error err = {{0}};
    assert_int_equal(mb_mesh_alloc(&m, 3, 1, 0, 0, 1, &err), MB_OK);
    const double p[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    memcpy(m.positions, p, sizeof p);
    m.indices[0] = 0;
    m.indices[1] = 1;
    m.indices[2] = 2;
    assert_int_equal(mb_mesh_validate(&m, "ok.obj", 1, &err), MB_OK);
    m.uvs[3] = NAN;
    assert_int_equal(mb_mesh_validate(&m, "nanuv.obj", 0, &err), MB_ERR_INPUT);
    assert_non_null(strstr(err.message, "nanuv.obj"));
    m.uvs[3] = 0;
    m.positions[4] = INFINITY;
    assert_int_equal(mb_mesh_validate(&m, "inf.obj", 0, &err), MB_ERR_INPUT);
    assert_non_null(strstr(err.message, "inf.obj"));
    m.positions[4] = 0;
    m.indices[1] = 3;
    assert_int_equal(mb_mesh_validate(&m, "range.obj", 0, &err), MB_ERR_INPUT);
    assert_non_null(strstr(err.message, "range.obj"));
    m.indices[1] = 1;
    float *uvs = m.uvs;
    m.uvs = NULL;
    assert_int_equal(mb_mesh_validate(&m, "nouv.obj", 0, &err), MB_OK);
    assert_int_equal(mb_mesh_validate(&m, "nouv.obj", 1, &err), MB_ERR_INPUT);
    assert_non_null(strstr(err.message, "nouv.obj"));
    m.uvs = uvs;
    m.triangle_count = 0;
    assert_int_equal(mb_mesh_validate(&m, "empty.obj", 0, &err), MB_ERR_INPUT);
    assert_non_null(strstr(err.message, "no triangles"));
    m.triangle_count = 1;
    m.triangle_materials = calloc(1, sizeof(uint32_t));
    assert_int_equal(mb_mesh_validate(&m, "mat.obj", 0, &err), MB_ERR_INPUT); /* no materials to index */
    mb_mesh_free(&m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_split_cube_is_outward),
        cmocka_unit_test(test_welded_normals_cube),
        cmocka_unit_test(test_normals_angle_weighted),
        cmocka_unit_test(test_stats_cube),
        cmocka_unit_test(test_stats_degenerate),
        cmocka_unit_test(test_stats_open_and_nonmanifold),
        cmocka_unit_test(test_alloc_copy_free),
        cmocka_unit_test(test_transform),
        cmocka_unit_test(test_validate),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
