/* bake_quads.c - the high poly's triangles paired into quads (bake/quads.h): every triangle in
 * exactly one quad whose Embree triangles are the input ones, hits mapped back to the same
 * points, the cases that must stay lone, and Embree's quad hits against a triangle scene's. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "bake/quads.h"
#include "bake/sampler.h"
#include "bake/scene.h"
#include "maskbake.h"
#include "test_util.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { GRID = 24 };

/* A GRID x GRID heightfield of quads over [0,1]^2, each split on a hashed diagonal; the
 * triangles shuffled and each started at a hashed corner, as an exporter may write them. */
static void heightfield(mb_mesh *m)
{
    const size_t n = GRID + 1;
    mb_error err = {{0}};
    mb_test_check(mb_mesh_alloc(m, n * n, 2 * GRID * GRID, 0, 0, 0, &err), &err);
    for (size_t j = 0; j < n; ++j)
        for (size_t i = 0; i < n; ++i) {
            double *p = m->positions + 3 * (j * n + i);
            p[0] = (double)i / GRID, p[1] = (double)j / GRID;
            p[2] = 0.01 * (double)(mb_hash4(3, (uint32_t)i, (uint32_t)j, 0) % 1000) / 1000.0; /* below the cells' 1/GRID */
        }
    uint32_t *order = malloc(m->triangle_count * sizeof *order);
    assert_non_null(order);
    for (uint32_t t = 0; t < m->triangle_count; ++t)
        order[t] = t;
    for (uint32_t t = (uint32_t)m->triangle_count - 1; t > 0; --t) { /* Fisher-Yates, hashed */
        uint32_t k = (uint32_t)(mb_hash4(5, t, 0, 0) % (t + 1)), x = order[t];
        order[t] = order[k], order[k] = x;
    }
    for (uint32_t j = 0; j < GRID; ++j)
        for (uint32_t i = 0; i < GRID; ++i) {
            const uint32_t a = j * (uint32_t)n + i, b = a + 1, c = a + (uint32_t)n + 1, d = a + (uint32_t)n;
            uint32_t tri[2][3];
            if (mb_hash4(7, i, j, 0) & 1)
                memcpy(tri, (uint32_t[2][3]){{a, b, c}, {a, c, d}}, sizeof tri);
            else
                memcpy(tri, (uint32_t[2][3]){{a, b, d}, {b, c, d}}, sizeof tri);
            for (int h = 0; h < 2; ++h) {
                const uint32_t slot = order[2 * (j * GRID + i) + (uint32_t)h];
                const int r = (int)(mb_hash4(11, slot, 0, 0) % 3);
                for (int k = 0; k < 3; ++k)
                    m->indices[3 * slot + (uint32_t)k] = tri[h][(k + r) % 3];
            }
        }
    free(order);
}

/* Is (x, y, z) the triangle t, up to a rotation (the same winding)? */
static int same_triangle(const uint32_t *t, uint32_t x, uint32_t y, uint32_t z)
{
    for (int r = 0; r < 3; ++r)
        if (t[r] == x && t[(r + 1) % 3] == y && t[(r + 2) % 3] == z)
            return 1;
    return 0;
}

/* Every triangle in exactly one quad, whose triangles (v0, v1, v3) and (v2, v3, v1) are the
 * input triangles it names, with their winding. */
static void assert_partition(const mb_mesh *m, const mb_quads *q)
{
    uint8_t *seen = calloc(m->triangle_count, 1);
    assert_non_null(seen);
    size_t pairs = 0;
    for (size_t k = 0; k < q->count; ++k) {
        const uint32_t *v = q->indices + 4 * k, *t = q->triangles + 2 * k;
        assert_true(t[0] < m->triangle_count);
        assert_false(seen[t[0]]);
        seen[t[0]] = 1;
        assert_true(same_triangle(m->indices + 3 * (size_t)t[0], v[0], v[1], v[3]));
        if (t[1] == MB_QUAD_NO_TRIANGLE) {
            assert_int_equal(v[2], v[3]);
            assert_memory_equal(v, m->indices + 3 * (size_t)t[0], 3 * sizeof *v); /* in its order */
            continue;
        }
        assert_true(t[1] < m->triangle_count);
        assert_false(seen[t[1]]);
        seen[t[1]] = 1;
        assert_true(same_triangle(m->indices + 3 * (size_t)t[1], v[2], v[3], v[1]));
        ++pairs;
    }
    for (size_t t = 0; t < m->triangle_count; ++t)
        assert_true(seen[t]);
    assert_int_equal(pairs, q->pairs);
    assert_int_equal(q->count, m->triangle_count - q->pairs);
    free(seen);
}

static void test_heightfield_pairs(void **state)
{
    (void)state;
    mb_mesh m = {0};
    heightfield(&m);
    mb_quads q;
    mb_error err = {{0}};
    /* In edge order, a greedy matching in shuffled order still pairs most: 0.88 of the
     * triangles (1,008 of 1,152), some of them as halves of neighbouring cells. */
    mb_test_check(mb_quads_pair(m.indices, m.triangle_count, m.vertex_count, NULL, &q, &err), &err);
    assert_partition(&m, &q);
    assert_true(2 * q.pairs >= 85 * m.triangle_count / 100);
    mb_quads_free(&q);

    /* Longest edge first, every cell comes back whole: its diagonal is its triangles' longest
     * edge (the heights stay below the cell size). */
    float *positions = malloc(3 * m.vertex_count * sizeof *positions);
    assert_non_null(positions);
    for (size_t i = 0; i < 3 * m.vertex_count; ++i)
        positions[i] = (float)m.positions[i];
    mb_test_check(mb_quads_pair(m.indices, m.triangle_count, m.vertex_count, positions, &q, &err), &err);
    free(positions);
    assert_partition(&m, &q);
    assert_int_equal(2 * q.pairs, m.triangle_count);
    for (size_t k = 0; k < q.count; ++k) {
        const uint32_t *c = q.indices + 4 * k;
        uint32_t lo = c[0];
        for (int i = 1; i < 4; ++i)
            lo = c[i] < lo ? c[i] : lo;
        const uint32_t cell[4] = {lo, lo + 1, lo + GRID + 1, lo + GRID + 2};
        for (int i = 0; i < 4; ++i)
            assert_true(c[i] == cell[0] || c[i] == cell[1] || c[i] == cell[2] || c[i] == cell[3]);
        assert_true(lo % (GRID + 1) < GRID); /* not a wrap across the grid's edge */
    }

    /* Embree's (u, v) over a quad, on either triangle, maps to the same point on the triangle
     * and barycentrics mb_quads_hit_triangle gives. */
    for (uint32_t k = 0; k < q.count; ++k)
        for (uint32_t s = 0; s < 16; ++s) {
            uint64_t h = mb_hash4(13, k, s, 0);
            float u = (float)((h & 0xffff) / 65535.0), v = (float)((h >> 16 & 0xffff) / 65535.0);
            if (q.triangles[2 * k + 1] == MB_QUAD_NO_TRIANGLE && u + v > 1)
                u = 1 - u, v = 1 - v; /* a lone triangle is hit on its first half only */
            const uint32_t *c = q.indices + 4 * (size_t)k;
            double want[3], got[3];
            for (int a = 0; a < 3; ++a) {
                const double p0 = m.positions[3 * c[0] + a], p1 = m.positions[3 * c[1] + a],
                             p2 = m.positions[3 * c[2] + a], p3 = m.positions[3 * c[3] + a];
                want[a] = u + v <= 1 ? (1 - u - v) * p0 + u * p1 + v * p3 : (u + v - 1) * p2 + (1 - u) * p3 + (1 - v) * p1;
            }
            uint32_t tri;
            float tu, tv;
            mb_quads_hit_triangle(&q, m.indices, k, u, v, &tri, &tu, &tv);
            assert_true(tri == q.triangles[2 * k] || tri == q.triangles[2 * k + 1]);
            assert_true(tu >= -1e-6f && tv >= -1e-6f && tu + tv <= 1 + 1e-6f);
            const uint32_t *t = m.indices + 3 * (size_t)tri;
            for (int a = 0; a < 3; ++a)
                got[a] = (1 - (double)tu - tv) * m.positions[3 * t[0] + a] + (double)tu * m.positions[3 * t[1] + a] +
                         (double)tv * m.positions[3 * t[2] + a];
            for (int a = 0; a < 3; ++a)
                assert_true(fabs(got[a] - want[a]) < 1e-6);
        }
    mb_quads_free(&q);
    mb_mesh_free(&m);
}

/* Neighbours that must not pair: the shared edge in the same direction (opposite windings),
 * a triangle with a repeated vertex, and a triangle's own turned-over copy; an edge three
 * triangles share pairs two of them at most. */
static void test_lone_cases(void **state)
{
    (void)state;
    mb_error err = {{0}};
    mb_quads q;
    const uint32_t flipped[] = {0, 1, 2, 1, 2, 3}; /* both hold 1 -> 2 */
    mb_test_check(mb_quads_pair(flipped, 2, 4, NULL, &q, &err), &err);
    assert_int_equal(q.pairs, 0);
    assert_int_equal(q.count, 2);
    mb_quads_free(&q);

    const uint32_t repeated[] = {0, 1, 1, 1, 0, 2}; /* (0,1,1) holds 1 -> 0's reverse */
    mb_test_check(mb_quads_pair(repeated, 2, 3, NULL, &q, &err), &err);
    assert_int_equal(q.pairs, 0);
    mb_quads_free(&q);

    const uint32_t doubled[] = {0, 1, 2, 0, 2, 1};
    mb_test_check(mb_quads_pair(doubled, 2, 3, NULL, &q, &err), &err);
    assert_int_equal(q.pairs, 0);
    mb_quads_free(&q);

    mb_mesh fan = {0};
    mb_test_check(mb_mesh_alloc(&fan, 5, 3, 0, 0, 0, &err), &err);
    const uint32_t fan_indices[] = {0, 1, 2, 1, 0, 3, 1, 0, 4}; /* edge 0-1 in three triangles */
    memcpy(fan.indices, fan_indices, sizeof fan_indices);
    mb_test_check(mb_quads_pair(fan.indices, 3, 5, NULL, &q, &err), &err);
    assert_int_equal(q.pairs, 1);
    assert_partition(&fan, &q);
    mb_quads_free(&q);
    mb_mesh_free(&fan);

    const uint32_t quad[] = {0, 1, 2, 2, 1, 3};
    mb_test_check(mb_quads_pair(quad, 2, 4, NULL, &q, &err), &err);
    assert_int_equal(q.pairs, 1);
    assert_int_equal(q.count, 1);
    const uint32_t want[4] = {0, 1, 3, 2};
    assert_memory_equal(q.indices, want, sizeof want);
    mb_quads_free(&q);
}

/* Rays down onto the heightfield through the quad scene and through the triangle scene
 * (MB_SCENE_TRIANGLES): the same triangle and the same point, whichever of Embree's quad
 * kernels this machine runs (their (u, v) conventions are documented to agree). */
static void test_embree_quads_match_triangles(void **state)
{
    (void)state;
    mb_mesh m = {0};
    heightfield(&m);
    mb_error err = {{0}};
    mb_scene quads, tris;
    mb_scene_options qo = {.threads = 1}, to = {.threads = 1, .bvh = MB_SCENE_TRIANGLES};
    mb_test_check(mb_scene_create(&quads, &m, &qo, &err), &err);
    mb_test_check(mb_scene_build(&quads, &err), &err);
    mb_test_check(mb_scene_create(&tris, &m, &to, &err), &err);
    mb_test_check(mb_scene_build(&tris, &err), &err);
    assert_true(quads.quads.count > 0 && quads.quads.count < m.triangle_count);
    assert_int_equal(tris.quads.count, 0);

    enum { RAYS = 20000 };
    int second_halves = 0, same = 0;
    for (uint32_t r = 0; r < RAYS; ++r) {
        uint64_t h = mb_hash4(17, r, 0, 0);
        const double x = 0.001 + 0.998 * (double)(h & 0xffffff) / 0xffffff;
        const double y = 0.001 + 0.998 * (double)(h >> 24 & 0xffffff) / 0xffffff;
        const double world[3] = {x, y, 1.0};
        struct RTCRayHit rh[2];
        float org[3];
        uint32_t tri[2];
        float u[2], v[2];
        const mb_scene *sc[2] = {&quads, &tris};
        for (int s = 0; s < 2; ++s) {
            mb_scene_local_point(sc[s], world, org);
            memset(&rh[s], 0, sizeof rh[s]);
            rh[s].ray.org_x = org[0], rh[s].ray.org_y = org[1], rh[s].ray.org_z = org[2];
            rh[s].ray.dir_z = -1.0f;
            rh[s].ray.tfar = INFINITY;
            rh[s].ray.mask = MB_SCENE_MASK_HIGH;
            rh[s].hit.geomID = RTC_INVALID_GEOMETRY_ID;
            struct RTCIntersectContext ctx;
            rtcInitIntersectContext(&ctx);
            rtcIntersect1(sc[s]->scene, &ctx, &rh[s]);
            assert_int_equal(rh[s].hit.geomID, sc[s]->high_geometry);
            u[s] = rh[s].hit.u, v[s] = rh[s].hit.v;
            if (s == 0 && u[0] + v[0] > 1)
                ++second_halves;
            tri[s] = mb_scene_triangle_of(sc[s], rh[s].hit.primID, &u[s], &v[s]);
        }
        assert_float_equal(rh[0].ray.tfar, rh[1].ray.tfar, 1e-6);
        if (tri[0] != tri[1])
            continue; /* a ray on a shared edge: either triangle is right */
        ++same;
        assert_float_equal(u[0], u[1], 1e-5);
        assert_float_equal(v[0], v[1], 1e-5);
    }
    assert_true(same >= RAYS - 20);
    assert_true(second_halves > RAYS / 4); /* both halves of the quads were hit and mapped */
    mb_scene_free(&quads);
    mb_scene_free(&tris);
    mb_mesh_free(&m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_heightfield_pairs),
        cmocka_unit_test(test_lone_cases),
        cmocka_unit_test(test_embree_quads_match_triangles),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
