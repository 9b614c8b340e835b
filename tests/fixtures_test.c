/* fixtures_test.c - the procedural fixtures are what the baker's accuracy is judged against, so
 * they are checked on their own: valid arrays, closed joins, documented normals and windings,
 * the analytic answers (against an independent quadrature of the visibility), determinism. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fixtures.h"
#include "test_util.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* ---------------------------------------------------------------- helpers */

static void face_normal(const mb_mesh *m, size_t t, double n[3], double c[3], double *area2)
{
    const uint32_t *ix = m->indices + 3 * t;
    const double *p0 = m->positions + 3 * ix[0], *p1 = m->positions + 3 * ix[1], *p2 = m->positions + 3 * ix[2];
    double e1[3], e2[3];
    for (int k = 0; k < 3; ++k) {
        e1[k] = p1[k] - p0[k];
        e2[k] = p2[k] - p0[k];
        c[k] = (p0[k] + p1[k] + p2[k]) / 3.0;
    }
    n[0] = e1[1] * e2[2] - e1[2] * e2[1];
    n[1] = e1[2] * e2[0] - e1[0] * e2[2];
    n[2] = e1[0] * e2[1] - e1[1] * e2[0];
    double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    *area2 = len;
    if (len > 0)
        for (int k = 0; k < 3; ++k)
            n[k] /= len;
}

static double uv_signed_area2(const mb_mesh *m, size_t t)
{
    const float *uv = m->uvs + 6 * t;
    return ((double)uv[2] - uv[0]) * ((double)uv[5] - uv[1]) - ((double)uv[4] - uv[0]) * ((double)uv[3] - uv[1]);
}

/* Finite positions, indices in range, unit normals; UVs present and in [0, 1] when is_low. */
static void check_valid(const mb_mesh *m, int is_low)
{
    assert_true(m->vertex_count > 0);
    assert_true(m->triangle_count > 0);
    assert_non_null(m->positions);
    assert_non_null(m->indices);
    for (size_t i = 0; i < 3 * m->vertex_count; ++i)
        assert_true(isfinite(m->positions[i]));
    for (size_t i = 0; i < 3 * m->triangle_count; ++i)
        assert_true(m->indices[i] < m->vertex_count);
    if (m->normals)
        for (size_t v = 0; v < m->vertex_count; ++v) {
            const float *n = m->normals + 3 * v;
            double len = sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
            assert_true(fabs(len - 1.0) < 1e-5);
        }
    if (is_low) {
        assert_non_null(m->uvs);
        for (size_t i = 0; i < 6 * m->triangle_count; ++i) {
            assert_true(isfinite(m->uvs[i]));
            assert_true(m->uvs[i] >= 0.0f && m->uvs[i] <= 1.0f);
        }
    }
}

/* Every triangle with area faces the way its corners' normals say (min_dot: 1 for flat
 * pieces, less for smooth normals on a faceted surface). */
static void check_winding_matches_normals(const mb_mesh *m, double min_dot)
{
    assert_non_null(m->normals);
    for (size_t t = 0; t < m->triangle_count; ++t) {
        double n[3], c[3], a2;
        face_normal(m, t, n, c, &a2);
        if (a2 < 1e-14)
            continue;
        for (int k = 0; k < 3; ++k) {
            const float *vn = m->normals + 3 * m->indices[3 * t + k];
            double d = n[0] * vn[0] + n[1] * vn[1] + n[2] * vn[2];
            if (d < min_dot)
                fail_msg("triangle %zu corner %d: face normal . vertex normal = %g < %g", t, k, d, min_dot);
        }
    }
}

/* Edges counted by welded (exactly equal) positions. */
typedef struct edge_rec {
    uint32_t a, b;  /* welded ids, a < b */
    int forward;    /* the triangle runs a -> b */
} edge_rec;

static const double *g_sort_positions;
static int cmp_vertex(const void *x, const void *y)
{
    const double *p = g_sort_positions + 3 * *(const uint32_t *)x, *q = g_sort_positions + 3 * *(const uint32_t *)y;
    for (int k = 0; k < 3; ++k)
        if (p[k] != q[k])
            return p[k] < q[k] ? -1 : 1;
    return 0;
}

static int cmp_edge(const void *x, const void *y)
{
    const edge_rec *e = x, *f = y;
    if (e->a != f->a)
        return e->a < f->a ? -1 : 1;
    if (e->b != f->b)
        return e->b < f->b ? -1 : 1;
    return 0;
}

typedef int (*boundary_ok_fn)(const double *p, const double *q, const void *ctx);

/* Checks that every welded edge is used by exactly two triangles running it in opposite
 * directions (closed and consistently wound), except edges on the allowed boundary.
 * Returns the number of boundary edges. */
static size_t check_closed(const mb_mesh *m, boundary_ok_fn boundary_ok, const void *ctx)
{
    size_t nv = m->vertex_count, nt = m->triangle_count;
    uint32_t *order = malloc(nv * sizeof *order), *weld = malloc(nv * sizeof *weld);
    edge_rec *edges = malloc(3 * nt * sizeof *edges);
    assert_non_null(order);
    assert_non_null(weld);
    assert_non_null(edges);
    for (uint32_t v = 0; v < nv; ++v)
        order[v] = v;
    g_sort_positions = m->positions;
    qsort(order, nv, sizeof *order, cmp_vertex);
    uint32_t id = 0;
    for (size_t i = 0; i < nv; ++i) {
        if (i > 0 && cmp_vertex(&order[i - 1], &order[i]) != 0)
            ++id;
        weld[order[i]] = id;
    }
    size_t ne = 0;
    for (size_t t = 0; t < nt; ++t)
        for (int k = 0; k < 3; ++k) {
            uint32_t a = weld[m->indices[3 * t + k]], b = weld[m->indices[3 * t + (k + 1) % 3]];
            assert_true(a != b); /* these fixtures have no degenerate triangles */
            edges[ne].a = a < b ? a : b;
            edges[ne].b = a < b ? b : a;
            edges[ne].forward = a < b;
            ++ne;
        }
    qsort(edges, ne, sizeof *edges, cmp_edge);
    /* Map a welded id back to one position for the boundary rule. */
    const double **where = malloc(((size_t)id + 1) * sizeof *where);
    assert_non_null(where);
    for (uint32_t v = 0; v < nv; ++v)
        where[weld[v]] = m->positions + 3 * v;
    size_t boundary = 0;
    for (size_t i = 0; i < ne;) {
        size_t j = i;
        int fwd = 0;
        while (j < ne && cmp_edge(&edges[i], &edges[j]) == 0)
            fwd += edges[j++].forward;
        size_t count = j - i;
        const double *p = where[edges[i].a], *q = where[edges[i].b];
        if (count == 1) {
            if (!boundary_ok(p, q, ctx))
                fail_msg("open edge (%g %g %g)-(%g %g %g)", p[0], p[1], p[2], q[0], q[1], q[2]);
            ++boundary;
        } else if (count != 2 || fwd != 1) {
            fail_msg("edge (%g %g %g)-(%g %g %g) used %zu times, %d forward", p[0], p[1], p[2], q[0], q[1], q[2],
                     count, fwd);
        }
        i = j;
    }
    free(where);
    free(order);
    free(weld);
    free(edges);
    return boundary;
}

static int no_boundary(const double *p, const double *q, const void *ctx)
{
    (void)p, (void)q, (void)ctx;
    return 0;
}

static int boundary_at_ground(const double *p, const double *q, const void *ctx)
{
    (void)ctx;
    return p[1] == 0.0 && q[1] == 0.0;
}

/* Open edges allowed only on the outline of the scene: at y = 0 and either on one of the
 * planes z = +-zend or on a line x = const with |x| >= xmin (the ground's outer edges). */
typedef struct outline_rule {
    double zend, xmin;
} outline_rule;
static int boundary_on_outline(const double *p, const double *q, const void *ctx)
{
    const outline_rule *o = ctx;
    if (p[1] != 0.0 || q[1] != 0.0)
        return 0;
    int end = fabs(p[2]) == o->zend && p[2] == q[2];
    int side = p[0] == q[0] && fabs(p[0]) >= o->xmin;
    return end || side;
}

/* Smooth normals agree with the angle-free (area-weighted) average of the facets around each
 * vertex to within min_dot. */
static void check_normals_match_facets(const mb_mesh *m, double min_dot)
{
    double *acc = calloc(3 * m->vertex_count, sizeof *acc);
    assert_non_null(acc);
    for (size_t t = 0; t < m->triangle_count; ++t) {
        double n[3], c[3], a2;
        face_normal(m, t, n, c, &a2);
        for (int k = 0; k < 3; ++k)
            for (int i = 0; i < 3; ++i)
                acc[3 * m->indices[3 * t + k] + i] += a2 * n[i];
    }
    for (size_t v = 0; v < m->vertex_count; ++v) {
        const double *a = acc + 3 * v;
        const float *n = m->normals + 3 * v;
        double len = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
        double d = (a[0] * n[0] + a[1] * n[1] + a[2] * n[2]) / len;
        if (d < min_dot)
            fail_msg("vertex %zu: normal . facet average = %g < %g", v, d, min_dot);
    }
    free(acc);
}

/* The well's only open edges are on the outer square of half-size *(double *)ctx. */
static int boundary_on_square(const double *p, const double *q, const void *ctx)
{
    double S = *(const double *)ctx;
    int on_x = fabs(p[0]) == S && p[0] == q[0], on_z = fabs(p[2]) == S && p[2] == q[2];
    return p[1] == 0.0 && q[1] == 0.0 && (on_x || on_z);
}

/* Cosine-weighted visible fraction by midpoint quadrature in (s = sin^2 theta, phi), where
 * cos theta dw / pi = ds dphi / (2 pi). visible(dir) says whether a ray escapes. */
typedef int (*visible_fn)(const double d[3], const void *ctx);
static double quadrature_ao(visible_fn visible, const void *ctx, int ns, int nphi)
{
    double sum = 0;
    for (int i = 0; i < ns; ++i) {
        double s = (i + 0.5) / ns, st = sqrt(s), ct = sqrt(1.0 - s);
        for (int j = 0; j < nphi; ++j) {
            double ph = 2.0 * M_PI * (j + 0.5) / nphi;
            const double d[3] = {st * cos(ph), ct, st * sin(ph)};
            sum += visible(d, ctx);
        }
    }
    return sum / ((double)ns * nphi);
}

typedef struct scene_params {
    double r, h, w, H, x;
} scene_params;

/* A ray from the well's floor at (x, 0) escapes iff it crosses the opening disk. */
static int well_visible(const double d[3], const void *ctx)
{
    const scene_params *s = ctx;
    double t = s->h / d[1], px = s->x + t * d[0], pz = t * d[2];
    return px * px + pz * pz <= s->r * s->r;
}

/* A ray from the trench floor at offset x escapes iff it leaves through the slot's top. */
static int trench_visible(const double d[3], const void *ctx)
{
    const scene_params *s = ctx;
    double px = s->x + s->h / d[1] * d[0];
    return fabs(px) <= 0.5 * s->w;
}

/* A ray from the floor at distance x from the wall escapes unless it meets the wall below H. */
static int wall_visible(const double d[3], const void *ctx)
{
    const scene_params *s = ctx;
    if (d[0] >= 0)
        return 1;
    return s->x / -d[0] * d[1] > s->H;
}

/* Distance from the origin to where the ray toward q first crosses mesh m (Moller-Trumbore),
 * as a multiple of |q|'s unit length; -1 when it misses. */
static double radial_hit(const mb_mesh *m, const double q[3])
{
    double len = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]), d[3] = {q[0] / len, q[1] / len, q[2] / len};
    double best = -1;
    for (size_t t = 0; t < m->triangle_count; ++t) {
        const double *p0 = m->positions + 3 * m->indices[3 * t], *p1 = m->positions + 3 * m->indices[3 * t + 1];
        const double *p2 = m->positions + 3 * m->indices[3 * t + 2];
        double e1[3], e2[3], pv[3], tv[3], qv[3];
        for (int k = 0; k < 3; ++k) {
            e1[k] = p1[k] - p0[k];
            e2[k] = p2[k] - p0[k];
            tv[k] = -p0[k];
        }
        pv[0] = d[1] * e2[2] - d[2] * e2[1];
        pv[1] = d[2] * e2[0] - d[0] * e2[2];
        pv[2] = d[0] * e2[1] - d[1] * e2[0];
        double det = e1[0] * pv[0] + e1[1] * pv[1] + e1[2] * pv[2];
        if (fabs(det) < 1e-15)
            continue;
        double bu = (tv[0] * pv[0] + tv[1] * pv[1] + tv[2] * pv[2]) / det;
        qv[0] = tv[1] * e1[2] - tv[2] * e1[1];
        qv[1] = tv[2] * e1[0] - tv[0] * e1[2];
        qv[2] = tv[0] * e1[1] - tv[1] * e1[0];
        double bv = (d[0] * qv[0] + d[1] * qv[1] + d[2] * qv[2]) / det;
        double dist = (e2[0] * qv[0] + e2[1] * qv[1] + e2[2] * qv[2]) / det;
        if (bu >= -1e-12 && bv >= -1e-12 && bu + bv <= 1 + 1e-12 && dist > 0 && (best < 0 || dist < best))
            best = dist;
    }
    return best;
}

/* ---------------------------------------------------------------- tests */

static void test_plane(void **state)
{
    (void)state;
    mb_mesh low, high;
    mb_error err = {{0}};
    assert_int_equal(mb_fixture_plane(4, &low, &high, &err), MB_OK);
    check_valid(&low, 1);
    check_valid(&high, 0);
    assert_int_equal(low.triangle_count, 32);
    check_winding_matches_normals(&low, 0.999999);
    assert_int_equal(low.vertex_count, high.vertex_count);
    assert_memory_equal(low.positions, high.positions, 3 * low.vertex_count * sizeof(double));
    for (size_t t = 0; t < low.triangle_count; ++t)
        for (int k = 0; k < 3; ++k) {
            const double *p = low.positions + 3 * low.indices[3 * t + k];
            assert_true(p[1] == 0.0);
            assert_float_equal(low.uvs[6 * t + 2 * k], (p[0] + 1.0) / 2.0, 1e-7);
            assert_float_equal(low.uvs[6 * t + 2 * k + 1], (p[2] + 1.0) / 2.0, 1e-7);
        }
    assert_int_equal(check_closed(&low, boundary_at_ground, NULL), 16);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

static void test_well(void **state)
{
    (void)state;
    const double r = 1.5, h = 2.0;
    mb_mesh low, high;
    mb_error err = {{0}};
    assert_int_equal(mb_fixture_well(r, h, 60, &low, &high, &err), MB_OK);
    check_valid(&low, 1);
    check_valid(&high, 0);
    check_winding_matches_normals(&low, 0.999999);
    check_winding_matches_normals(&high, 0.99);
    double S = 4.0 * r;
    size_t boundary = check_closed(&high, boundary_on_square, &S);
    assert_true(boundary >= 64); /* 60 outline points and the 4 corners */
    assert_true(boundary == 64);

    /* The low lies on the floor, inside the disk, with the documented UVs. */
    double s = 0.7 * r;
    for (size_t t = 0; t < low.triangle_count; ++t)
        for (int k = 0; k < 3; ++k) {
            const double *p = low.positions + 3 * low.indices[3 * t + k];
            assert_true(p[1] == -h);
            assert_true(fabs(p[0]) <= s && fabs(p[2]) <= s);
            assert_float_equal(low.uvs[6 * t + 2 * k], p[0] / (2 * s) + 0.5, 1e-6);
            assert_float_equal(low.uvs[6 * t + 2 * k + 1], p[2] / (2 * s) + 0.5, 1e-6);
        }
    /* Ground and floor face up, the wall faces the axis and spans exactly [-h, 0] at radius r. */
    size_t wall = 0, floor = 0, ground = 0;
    for (size_t t = 0; t < high.triangle_count; ++t) {
        double n[3], c[3], a2;
        face_normal(&high, t, n, c, &a2);
        assert_true(a2 > 0);
        if (c[1] == 0.0) {
            assert_true(n[1] > 0.999999);
            ++ground;
        } else if (c[1] == -h) {
            assert_true(n[1] > 0.999999);
            ++floor;
        } else {
            double rc = hypot(c[0], c[2]);
            assert_true(fabs(n[1]) < 1e-9);
            assert_true((-n[0] * c[0] - n[2] * c[2]) / rc > 0.99);
            ++wall;
        }
    }
    assert_true(wall > 0 && floor > 0 && ground > 0);
    for (size_t v = 0; v < high.vertex_count; ++v) {
        const double *p = high.positions + 3 * v;
        assert_true(p[1] <= 0.0 && p[1] >= -h);
        if (p[1] < 0.0 && p[1] > -h)
            assert_true(fabs(hypot(p[0], p[2]) - r) < 1e-12);
        if (p[1] == 0.0)
            assert_true(hypot(p[0], p[2]) >= r * (1 - 1e-12));
        if (p[1] == -h)
            assert_true(hypot(p[0], p[2]) <= r * (1 + 1e-12));
        const float *vn = high.normals + 3 * v;
        if (p[1] < 0.0 && p[1] > -h) /* wall vertex: normal toward the axis */
            assert_true((-vn[0] * p[0] - vn[2] * p[2]) / hypot(p[0], p[2]) > 0.99999);
    }
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

static void test_trench(void **state)
{
    (void)state;
    const double w = 1.0, h = 0.5, L = 20.0;
    mb_mesh low, high;
    mb_error err = {{0}};
    assert_int_equal(mb_fixture_trench(w, h, L, &low, &high, &err), MB_OK);
    check_valid(&low, 1);
    check_valid(&high, 0);
    check_winding_matches_normals(&low, 0.999999);
    check_winding_matches_normals(&high, 0.999999);
    outline_rule outline = {0.5 * L, 2.5 * w};
    assert_true(check_closed(&high, boundary_on_outline, &outline) > 0);
    for (size_t v = 0; v < low.vertex_count; ++v) {
        const double *p = low.positions + 3 * v;
        assert_true(p[1] == -h && fabs(p[0]) <= 0.45 * w && fabs(p[2]) <= w);
    }
    for (size_t t = 0; t < low.triangle_count; ++t)
        for (int k = 0; k < 3; ++k) {
            const double *p = low.positions + 3 * low.indices[3 * t + k];
            assert_float_equal(low.uvs[6 * t + 2 * k], p[0] / (0.9 * w) + 0.5, 1e-6);
            assert_float_equal(low.uvs[6 * t + 2 * k + 1], p[2] / (2 * w) + 0.5, 1e-6);
        }
    /* Walls face the centre line, end walls the middle, floor and ground up. */
    for (size_t t = 0; t < high.triangle_count; ++t) {
        double n[3], c[3], a2;
        face_normal(&high, t, n, c, &a2);
        if (c[1] == 0.0 || c[1] == -h)
            assert_true(n[1] > 0.999999);
        else if (fabs(c[2]) == 0.5 * L)
            assert_true(n[2] * -c[2] > 0 && fabs(n[2]) > 0.999999);
        else
            assert_true(fabs(c[0]) == 0.5 * w && n[0] * -c[0] > 0 && fabs(n[0]) > 0.999999);
    }
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

static void test_wall(void **state)
{
    (void)state;
    const double H = 2.0, a0 = 0.25, a1 = 3.0;
    mb_mesh low, high;
    mb_error err = {{0}};
    assert_int_equal(mb_fixture_wall(H, a0, a1, &low, &high, &err), MB_OK);
    check_valid(&low, 1);
    check_valid(&high, 0);
    check_winding_matches_normals(&low, 0.999999);
    check_winding_matches_normals(&high, 0.999999);
    outline_rule outline = {100.0 * H, a1};
    assert_true(check_closed(&high, boundary_on_outline, &outline) > 0);
    for (size_t t = 0; t < low.triangle_count; ++t)
        for (int k = 0; k < 3; ++k) {
            const double *p = low.positions + 3 * low.indices[3 * t + k];
            assert_true(p[1] == 0.0 && p[0] >= a0 && p[0] <= a1);
            assert_float_equal(low.uvs[6 * t + 2 * k], (p[0] - a0) / (a1 - a0), 1e-6);
            assert_float_equal(low.uvs[6 * t + 2 * k + 1], p[2] / (2 * H) + 0.5, 1e-6);
        }
    /* The face the distance is measured from is the plane x = 0, facing +X, of height H;
     * nothing of the high poly is at x > 0 above the floor. */
    int found_face = 0;
    for (size_t t = 0; t < high.triangle_count; ++t) {
        double n[3], c[3], a2;
        face_normal(&high, t, n, c, &a2);
        if (c[0] == 0.0 && c[1] > 0) {
            assert_true(n[0] > 0.999999);
            found_face = 1;
        }
        if (c[0] > 0)
            assert_true(c[1] == 0.0 && n[1] > 0.999999);
    }
    assert_true(found_face);
    double ymax = 0;
    for (size_t v = 0; v < high.vertex_count; ++v)
        ymax = fmax(ymax, high.positions[3 * v + 1]);
    assert_true(ymax == H);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

static void test_spheres(void **state)
{
    (void)state;
    const double amp = 0.05;
    mb_mesh low, high;
    mb_error err = {{0}};
    assert_int_equal(mb_fixture_spheres(20000, amp, &low, &high, &err), MB_OK);
    check_valid(&low, 1);
    check_valid(&high, 0);
    check_winding_matches_normals(&low, 0.9);
    assert_true(high.triangle_count > 18000 && high.triangle_count < 22000);
    assert_true(check_closed(&high, no_boundary, NULL) == 0);
    for (size_t v = 0; v < low.vertex_count; ++v) {
        const double *p = low.positions + 3 * v;
        assert_true(fabs(sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) - 1.0) < 1e-12);
    }
    double rmin = 2, rmax = 0;
    for (size_t v = 0; v < high.vertex_count; ++v) {
        const double *p = high.positions + 3 * v;
        double rr = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        rmin = fmin(rmin, rr);
        rmax = fmax(rmax, rr);
    }
    assert_true(rmin >= 1 - amp - 1e-12 && rmax <= 1 + amp + 1e-12);
    assert_true(rmax - rmin > amp); /* it is displaced */
    for (size_t t = 0; t < high.triangle_count; ++t) {
        double n[3], c[3], a2;
        face_normal(&high, t, n, c, &a2);
        assert_true(n[0] * c[0] + n[1] * c[1] + n[2] * c[2] > 0);
    }
    /* The low closes by position (its seam and poles are split only for UVs), and u = 0 and
     * u = 1 both occur at the seam. */
    assert_true(check_closed(&low, no_boundary, NULL) == 0);
    int u0 = 0, u1 = 0;
    for (size_t i = 0; i < 3 * low.triangle_count; ++i) {
        u0 |= low.uvs[2 * i] == 0.0f;
        u1 |= low.uvs[2 * i] == 1.0f;
    }
    assert_true(u0 && u1);
    /* No UV triangle is degenerate and all wind the same way (no accidental mirroring). */
    double sign = uv_signed_area2(&low, 0);
    for (size_t t = 0; t < low.triangle_count; ++t)
        assert_true(uv_signed_area2(&low, t) * sign > 0);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

static void test_sculpt(void **state)
{
    (void)state;
    mb_mesh low, high, low2, high2;
    mb_error err = {{0}};
    assert_int_equal(mb_fixture_sculpt(10000, &low, &high, &err), MB_OK);
    assert_int_equal(mb_fixture_sculpt(10000, &low2, &high2, &err), MB_OK);
    check_valid(&low, 1);
    check_valid(&high, 0);
    assert_true(high.triangle_count >= 9000 && high.triangle_count <= 11000);
    assert_true(low.triangle_count >= 300 && low.triangle_count <= 2000);

    /* Deterministic: two builds are identical bit for bit. */
    assert_int_equal(high.vertex_count, high2.vertex_count);
    assert_int_equal(high.triangle_count, high2.triangle_count);
    assert_memory_equal(high.positions, high2.positions, 3 * high.vertex_count * sizeof(double));
    assert_memory_equal(high.indices, high2.indices, 3 * high.triangle_count * sizeof(uint32_t));
    assert_int_equal(low.vertex_count, low2.vertex_count);
    assert_memory_equal(low.positions, low2.positions, 3 * low.vertex_count * sizeof(double));
    assert_memory_equal(low.normals, low2.normals, 3 * low.vertex_count * sizeof(float));
    assert_memory_equal(low.indices, low2.indices, 3 * low.triangle_count * sizeof(uint32_t));
    assert_memory_equal(low.uvs, low2.uvs, 6 * low.triangle_count * sizeof(float));

    /* Both closed and outward; the low's smooth normals agree with its facets. */
    assert_true(check_closed(&high, no_boundary, NULL) == 0);
    assert_true(check_closed(&low, no_boundary, NULL) == 0);
    check_winding_matches_normals(&low, 0.8);
    check_normals_match_facets(&low, 0.99);
    for (size_t t = 0; t < high.triangle_count; ++t) {
        double n[3], c[3], a2;
        face_normal(&high, t, n, c, &a2);
        assert_true(n[0] * c[0] + n[1] * c[1] + n[2] * c[2] > 0);
    }
    /* Low and high are close but not equal: along each high vertex's direction from the centre
     * the low surface is within 0.1, and the high's detail departs from it by more than 0.02. */
    double max_dev = 0;
    for (size_t u = 0; u < high.vertex_count; ++u) {
        const double *q = high.positions + 3 * u;
        double rq = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
        double t = radial_hit(&low, q);
        assert_true(t > 0);
        assert_true(fabs(t - rq) < 0.1);
        max_dev = fmax(max_dev, fabs(t - rq));
    }
    assert_true(max_dev > 0.02);
    /* Atlas: every UV triangle lies inside one cell of the 3 x 2 grid, at least a gutter away
     * from the cell's border, and all charts wind the same way. */
    double sign = uv_signed_area2(&low, 0);
    int cells_used[6] = {0};
    for (size_t t = 0; t < low.triangle_count; ++t) {
        const float *uv = low.uvs + 6 * t;
        int cu = (int)(uv[0] * 3), cv = (int)(uv[1] * 2);
        assert_true(cu >= 0 && cu < 3 && cv >= 0 && cv < 2);
        for (int k = 0; k < 3; ++k) {
            double lu = uv[2 * k] * 3.0 - cu, lv = uv[2 * k + 1] * 2.0 - cv;
            assert_true(lu >= 0.06 && lu <= 0.94 && lv >= 0.04 && lv <= 0.96);
        }
        cells_used[cv * 3 + cu] = 1;
        assert_true(uv_signed_area2(&low, t) * sign > 0);
    }
    for (int c = 0; c < 6; ++c)
        assert_true(cells_used[c]);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
    mb_mesh_free(&low2);
    mb_mesh_free(&high2);
}

static void test_seam_cube(void **state)
{
    (void)state;
    mb_mesh low, high;
    mb_error err = {{0}};
    assert_int_equal(mb_fixture_seam_cube(&low, &high, &err), MB_OK);
    check_valid(&low, 1);
    check_valid(&high, 0);
    assert_int_equal(low.vertex_count, 24);
    assert_int_equal(low.triangle_count, 12);
    check_winding_matches_normals(&low, 0.999999); /* split normals: each vertex is its face's */
    assert_true(check_closed(&low, no_boundary, NULL) == 0);
    for (size_t t = 0; t < low.triangle_count; ++t) {
        double n[3], c[3], a2;
        face_normal(&low, t, n, c, &a2);
        assert_float_equal(n[0] * c[0] + n[1] * c[1] + n[2] * c[2], 1.0, 1e-12); /* outward, face plane at 1 */
    }
    /* Six charts in six distinct cells: the two triangles of a face share a cell. */
    int cells_used[6] = {0};
    for (size_t f = 0; f < 6; ++f) {
        int cell = -1;
        for (size_t t = 2 * f; t < 2 * f + 2; ++t)
            for (int k = 0; k < 3; ++k) {
                const float *uv = low.uvs + 6 * t + 2 * k;
                int c = (int)(uv[1] * 2) * 3 + (int)(uv[0] * 3);
                if (cell < 0)
                    cell = c;
                assert_int_equal(c, cell);
            }
        assert_false(cells_used[cell]);
        cells_used[cell] = 1;
    }
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* Counts triangles whose UV triangle contains the point (u, v), either winding. */
static int uv_cover_count(const mb_mesh *m, double u, double v)
{
    int count = 0;
    for (size_t t = 0; t < m->triangle_count; ++t) {
        const float *uv = m->uvs + 6 * t;
        double a = uv_signed_area2(m, t);
        if (a == 0)
            continue;
        double s = a > 0 ? 1 : -1, e[3];
        for (int k = 0; k < 3; ++k) {
            const float *p = uv + 2 * k, *q = uv + 2 * ((k + 1) % 3);
            e[k] = s * (((double)q[0] - p[0]) * (v - p[1]) - ((double)q[1] - p[1]) * (u - p[0]));
        }
        count += e[0] >= 0 && e[1] >= 0 && e[2] >= 0;
    }
    return count;
}

static void test_hard_plane(void **state)
{
    (void)state;
    mb_mesh low, high;
    mb_error err = {{0}};
    assert_int_equal(mb_fixture_hard_plane(&low, &high, &err), MB_OK);
    check_valid(&low, 1);
    check_valid(&high, 0);
    check_winding_matches_normals(&low, 0.999999);
    int sliver = 0, zero3d = 0, zero_uv_only = 0, pos_uv = 0, neg_uv = 0, duplicate = 0;
    for (size_t t = 0; t < low.triangle_count; ++t) {
        double n[3], c[3], a2;
        face_normal(&low, t, n, c, &a2);
        assert_true(c[1] == 0.0 && fabs(c[0]) <= 1 && fabs(c[2]) <= 1);
        double longest = 0;
        for (int k = 0; k < 3; ++k) {
            const double *p = low.positions + 3 * low.indices[3 * t + k];
            const double *q = low.positions + 3 * low.indices[3 * t + (k + 1) % 3];
            longest = fmax(longest, hypot(q[0] - p[0], q[2] - p[2]));
        }
        double uva = uv_signed_area2(&low, t);
        if (a2 == 0) {
            ++zero3d;
            assert_true(uva == 0);
        } else {
            /* aspect = longest edge / height on it = longest^2 / (2 area) */
            sliver += longest * longest / a2 > 5e5;
            zero_uv_only += uva == 0;
            pos_uv += uva > 0;
            neg_uv += uva < 0;
        }
        for (size_t s = 0; s < t; ++s)
            duplicate += !memcmp(low.indices + 3 * s, low.indices + 3 * t, 3 * sizeof(uint32_t));
    }
    assert_true(sliver >= 3);
    assert_true(zero3d >= 2);
    assert_true(zero_uv_only >= 1);
    assert_true(pos_uv > 0 && neg_uv > 0); /* a mirrored island */
    assert_true(duplicate >= 1);
    /* Overlapping island on u in [0.25, 0.5] x v in [0.5, 1]; its own place stays empty. */
    assert_true(uv_cover_count(&low, 0.4, 0.7) >= 2);
    assert_int_equal(uv_cover_count(&low, 0.9, 0.7), 0);
    assert_int_equal(uv_cover_count(&low, 0.1, 0.3), 1);
    assert_int_equal(uv_cover_count(&low, 0.6, 0.8), 1); /* mirrored, not overlapping */
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

static void test_analytic(void **state)
{
    (void)state;
    const double rs[] = {0.5, 1.0, 2.0}, hs[] = {0.25, 1.0, 3.0};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            double r = rs[i], h = hs[j], w = rs[i];
            assert_float_equal(mb_fixture_well_ao(r, h, 0.0), r * r / (r * r + h * h), 1e-12);
            assert_float_equal(mb_fixture_trench_ao(w, h, 0.0), w / sqrt(w * w + 4 * h * h), 1e-12);
        }
    assert_float_equal(mb_fixture_wall_ao(1.0, 0.0), 0.5, 1e-15);
    assert_float_equal(mb_fixture_wall_ao(2.5, 0.0), 0.5, 1e-15);
    assert_true(mb_fixture_wall_ao(1.0, 1e6) > 1.0 - 1e-9);
    assert_true(mb_fixture_wall_ao(1.0, 1.0) < mb_fixture_wall_ao(1.0, 2.0));

    /* Off-centre values against an independent quadrature of the visibility (its error is
     * below 1/(2 * 800) even where the visibility edge runs along a grid line). */
    const double xs[] = {0.0, 0.3, 0.6, 0.9, 0.99};
    for (int i = 0; i < 5; ++i) {
        scene_params well = {.r = 1.0, .h = 0.8, .x = xs[i]};
        assert_float_equal(mb_fixture_well_ao(1.0, 0.8, xs[i]), quadrature_ao(well_visible, &well, 800, 800), 1e-3);
        scene_params trench = {.w = 2.0, .h = 0.7, .x = xs[i]};
        assert_float_equal(mb_fixture_trench_ao(2.0, 0.7, xs[i]), quadrature_ao(trench_visible, &trench, 800, 800),
                           1e-3);
        scene_params wall = {.H = 1.3, .x = 0.2 + xs[i]};
        assert_float_equal(mb_fixture_wall_ao(1.3, 0.2 + xs[i]), quadrature_ao(wall_visible, &wall, 800, 800), 1e-3);
    }
}

/* The generator's default formats keep what the tests above check: per-corner UVs of the low
 * (OBJ, v flipped on the way out and back) and the closed joins of the high (binary PLY). */
static void test_round_trip(void **state)
{
    (void)state;
    const char *dir = mb_test_scratch_dir("fixtures_test");
    assert_non_null(dir);
    const char *low_path = mb_test_path("low.obj"), *high_path = mb_test_path("high.ply");
    mb_mesh low, high, low2, high2;
    mb_error err = {{0}};
    assert_int_equal(mb_fixture_well(1.0, 1.0, 48, &low, &high, &err), MB_OK);
    if (mb_mesh_save(low_path, &low, &err) != MB_OK || mb_mesh_save(high_path, &high, &err) != MB_OK)
        fail_msg("save: %s", err.message);
    if (mb_mesh_load(low_path, NULL, &low2, &err) != MB_OK || mb_mesh_load(high_path, NULL, &high2, &err) != MB_OK)
        fail_msg("load: %s", err.message);
    assert_int_equal(low2.triangle_count, low.triangle_count);
    assert_non_null(low2.uvs);
    for (size_t t = 0; t < low.triangle_count; ++t)
        for (int k = 0; k < 3; ++k) {
            const double *p = low.positions + 3 * low.indices[3 * t + k];
            const double *q = low2.positions + 3 * low2.indices[3 * t + k];
            for (int i = 0; i < 3; ++i)
                assert_float_equal(p[i], q[i], 1e-6);
            assert_float_equal(low.uvs[6 * t + 2 * k], low2.uvs[6 * t + 2 * k], 1e-6);
            assert_float_equal(low.uvs[6 * t + 2 * k + 1], low2.uvs[6 * t + 2 * k + 1], 1e-6);
        }
    assert_int_equal(high2.triangle_count, high.triangle_count);
    double S = 4.0;
    assert_int_equal(check_closed(&high2, boundary_on_square, &S), check_closed(&high, boundary_on_square, &S));
    mb_test_remove_tree(dir);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
    mb_mesh_free(&low2);
    mb_mesh_free(&high2);
}

static void test_bad_arguments(void **state)
{
    (void)state;
    mb_mesh low, high;
    mb_error err = {{0}};
    assert_int_equal(mb_fixture_well(-1.0, 1.0, 64, &low, &high, &err), MB_ERR_USAGE);
    assert_true(strstr(err.message, "well") != NULL);
    assert_null(low.positions);
    assert_null(high.positions);
    assert_int_equal(mb_fixture_well(1.0, NAN, 64, &low, &high, &err), MB_ERR_USAGE);
    assert_int_equal(mb_fixture_well(1.0, 1.0, 2, &low, &high, &err), MB_ERR_USAGE);
    assert_int_equal(mb_fixture_plane(0, &low, &high, &err), MB_ERR_USAGE);
    assert_int_equal(mb_fixture_trench(1.0, 0.0, 10.0, &low, &high, &err), MB_ERR_USAGE);
    assert_int_equal(mb_fixture_wall(1.0, 0.5, 0.5, &low, &high, &err), MB_ERR_USAGE);
    assert_int_equal(mb_fixture_sculpt(0, &low, &high, &err), MB_ERR_USAGE);
    assert_int_equal(mb_fixture_spheres(1000, 0.7, &low, &high, &err), MB_ERR_USAGE);
    /* Either output may be NULL. */
    assert_int_equal(mb_fixture_well(1.0, 1.0, 16, NULL, &high, &err), MB_OK);
    check_valid(&high, 0);
    mb_mesh_free(&high);
    assert_int_equal(mb_fixture_sculpt(1000, &low, NULL, &err), MB_OK);
    check_valid(&low, 1);
    mb_mesh_free(&low);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_plane),       cmocka_unit_test(test_well),      cmocka_unit_test(test_trench),
        cmocka_unit_test(test_wall),        cmocka_unit_test(test_spheres),   cmocka_unit_test(test_sculpt),
        cmocka_unit_test(test_seam_cube),   cmocka_unit_test(test_hard_plane), cmocka_unit_test(test_analytic),
        cmocka_unit_test(test_round_trip),  cmocka_unit_test(test_bad_arguments),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
