/* mesh_orientation.c - which closed parts of a mesh are inside out (mesh/orientation.c): cubes
 * built here, outward, reversed, with normals that contradict the winding, with one face turned,
 * open, and far from the origin. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdlib.h>
#include <string.h>

#include "maskbake.h"
#include "mesh/orientation.h"

/* `cubes` cubes of side 2, cube k centred at (offset + 4k, 0, 0), each face with its own four
 * vertices (split, as exporters write hard edges; welding joins them), 12 triangles wound CCW
 * seen from outside. reverse_mask bit k: cube k's winding reversed. normals: outward vertex
 * normals whatever the winding. drop_face: cube 0 loses its +x face (an open box), -1 none. */
static void make_cubes(mb_mesh *m, int cubes, double offset, unsigned reverse_mask, int normals, int drop_face)
{
    mb_error err;
    const int faces = 6 * cubes - (drop_face >= 0);
    assert_int_equal(mb_mesh_alloc(m, (size_t)(4 * faces), (size_t)(2 * faces), normals, 0, 0, &err), MB_OK);
    int f_out = 0;
    for (int k = 0; k < cubes; ++k)
        for (int f = 0; f < 6; ++f) {
            if (k == 0 && f == drop_face)
                continue;
            const int axis = f / 2, u = (axis + 1) % 3, v = (axis + 2) % 3;
            const double s = (f % 2) ? 1.0 : -1.0;
            const double cu[4] = {-1, 1, 1, -1}, cv[4] = {-1, -1, 1, 1};
            for (int c = 0; c < 4; ++c) {
                double *p = m->positions + 3 * (4 * f_out + c);
                p[axis] = s;
                p[u] = cu[c];
                p[v] = s > 0 ? cv[c] : -cv[c];
                p[0] += offset + 4.0 * k;
                if (normals)
                    m->normals[3 * (4 * f_out + c) + axis] = (float)s;
            }
            const uint32_t b = (uint32_t)(4 * f_out);
            uint32_t idx[6] = {b, b + 1, b + 2, b, b + 2, b + 3};
            if (reverse_mask >> k & 1)
                for (int t = 0; t < 2; ++t) {
                    uint32_t x = idx[3 * t + 1];
                    idx[3 * t + 1] = idx[3 * t + 2], idx[3 * t + 2] = x;
                }
            memcpy(m->indices + 6 * f_out, idx, sizeof idx);
            ++f_out;
        }
}

/* The triangles of inside-out parts; flags[t] = 1 for them. *closed_out: those of closed parts. */
static size_t inside_out_count_closed(const mb_mesh *m, uint8_t *flags, size_t *closed_out)
{
    mb_error err;
    size_t n = 99, closed = 99;
    uint8_t state[48];
    assert_int_equal(mb_mesh_part_orientation(m, state, &closed, &n, &err), MB_OK);
    size_t check = 0, check_closed = 0;
    for (size_t t = 0; t < m->triangle_count; ++t) {
        flags[t] = state[t] == MB_PART_INSIDE_OUT;
        check += flags[t];
        check_closed += state[t] != MB_PART_OPEN;
    }
    assert_int_equal(check, n);
    assert_int_equal(check_closed, closed);
    if (closed_out)
        *closed_out = closed;
    return n;
}

static size_t inside_out_count(const mb_mesh *m, uint8_t *flags)
{
    return inside_out_count_closed(m, flags, NULL);
}

static void outward_and_reversed(void **state)
{
    (void)state;
    mb_mesh m = {0};
    uint8_t flags[48];
    size_t closed = 0;
    make_cubes(&m, 1, 0, 0, 0, -1);
    assert_int_equal(inside_out_count_closed(&m, flags, &closed), 0);
    assert_int_equal(closed, 12);
    mb_mesh_free(&m);
    make_cubes(&m, 1, 0, 1, 0, -1); /* wound inside out, no normals: its winding decides */
    assert_int_equal(inside_out_count(&m, flags), 12);
    mb_mesh_free(&m);
    make_cubes(&m, 1, 0, 1, 1, -1); /* wound inside out, outward normals: the normals decide */
    assert_int_equal(inside_out_count(&m, flags), 0);
    mb_mesh_free(&m);
}

static void only_the_reversed_part_far_from_the_origin(void **state)
{
    (void)state;
    mb_mesh m = {0};
    uint8_t flags[48];
    make_cubes(&m, 3, 1e7, 2, 0, -1); /* the middle cube of three, 10^7 from the origin */
    assert_int_equal(inside_out_count(&m, flags), 12);
    for (size_t t = 0; t < m.triangle_count; ++t)
        assert_int_equal(flags[t], t >= 12 && t < 24);
    mb_mesh_free(&m);
}

static void open_or_mixed_parts_are_left(void **state)
{
    (void)state;
    mb_mesh m = {0};
    uint8_t flags[48];
    size_t closed = 99;
    make_cubes(&m, 1, 0, 1, 0, 0); /* an open box, wound inside out: its shape does not say */
    assert_int_equal(inside_out_count_closed(&m, flags, &closed), 0);
    assert_int_equal(closed, 0);
    mb_mesh_free(&m);
    make_cubes(&m, 1, 0, 1, 0, -1); /* inside out but for one face: the part faces both ways */
    for (int t = 0; t < 2; ++t) {
        uint32_t *idx = m.indices + 3 * t, x = idx[1];
        idx[1] = idx[2], idx[2] = x;
    }
    assert_int_equal(inside_out_count_closed(&m, flags, &closed), 0);
    assert_int_equal(closed, 0);
    mb_mesh_free(&m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(outward_and_reversed),
        cmocka_unit_test(only_the_reversed_part_far_from_the_origin),
        cmocka_unit_test(open_or_mixed_parts_are_left),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
