/* mesh_load.c - mb_mesh_load (maskbake's readers) and mb_mesh_save (OpenMesh's writers): counts,
 * per-corner UVs across seams, the v-flip convention, vertex colours, triangulation, non-manifold
 * faces without noise, round trips, and every kind of bad input giving MB_ERR_INPUT with the
 * file name. The meshes are written by hand here so each expected value is visible next to its
 * input. The format variants of the readers are tested in mesh_readers.c. */
#define _XOPEN_SOURCE 700
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "maskbake.h"
#include "test_util.h"

static int setup_dir(void **state)
{
    (void)state;
    return mb_test_scratch_dir("mesh-load") ? 0 : -1;
}

/* Unlike the other groups, a scratch directory that cannot be removed fails the run. */
static int teardown_dir(void **state)
{
    (void)state;
    return mb_test_remove_tree(mb_test_scratch());
}

static const char *write_bytes(const char *name, const void *data, size_t size)
{
    return mb_test_write_file(mb_test_path(name), data, size);
}

static const char *write_text(const char *name, const char *text)
{
    return mb_test_write_text(mb_test_path(name), text);
}

static int is_zeroed(const mb_mesh *m)
{
    static const mb_mesh zero;
    return memcmp(m, &zero, sizeof zero) == 0;
}

/* Loads a file that must fail with MB_ERR_INPUT, a message naming it, and *out zeroed. */
static void expect_input_error(const char *path, int require_uvs, const char *fragment)
{
    mb_mesh m;
    memset(&m, 0x5a, sizeof m);
    mb_error err = {{0}};
    mb_load_options o = {.require_uvs = require_uvs};
    mb_result r = mb_mesh_load(path, &o, &m, &err);
    if (r != MB_ERR_INPUT || !strstr(err.message, path) || (fragment && !strstr(err.message, fragment)))
        print_error("load %s: result %d, message '%s' (wanted '%s')\n", path, r, err.message,
                    fragment ? fragment : "");
    assert_int_equal(r, MB_ERR_INPUT);
    assert_non_null(strstr(err.message, path));
    if (fragment)
        assert_non_null(strstr(err.message, fragment));
    assert_null(strchr(err.message, '\n'));
    assert_true(is_zeroed(&m));
}

static void load_ok(const char *path, mb_mesh *m)
{
    mb_error err = {{0}};
    mb_result r = mb_mesh_load(path, NULL, m, &err);
    if (r != MB_OK)
        print_error("load %s: %s\n", path, err.message);
    assert_int_equal(r, MB_OK);
}

/* Runs a load and the mesh's stats (whose non-manifold count builds an OpenMesh halfedge mesh)
 * with stdout and stderr redirected to files; returns how many bytes were printed. */
static long load_capturing_output(const char *path, mb_mesh *m, mb_mesh_stats *stats, mb_result *r)
{
    const char *cap = mb_test_path("captured.txt");
    fflush(stdout);
    fflush(stderr);
    int saved_out = dup(1), saved_err = dup(2);
    int fd = open(cap, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    assert_true(fd >= 0 && saved_out >= 0 && saved_err >= 0);
    dup2(fd, 1);
    dup2(fd, 2);
    mb_error err = {{0}};
    *r = mb_mesh_load(path, NULL, m, &err);
    if (*r == MB_OK)
        *r = mb_mesh_compute_stats(m, stats, &err);
    fflush(stdout);
    fflush(stderr);
    dup2(saved_out, 1);
    dup2(saved_err, 2);
    close(saved_out);
    close(saved_err);
    close(fd);
    struct stat st;
    assert_int_equal(stat(cap, &st), 0);
    if (*r != MB_OK)
        print_error("load %s: %s\n", path, err.message);
    return (long)st.st_size;
}

static const float *corner_uv(const mb_mesh *m, size_t t, int j) { return m->uvs + 6 * t + 2 * j; }
static const double *corner_pos(const mb_mesh *m, size_t t, int j)
{
    return m->positions + 3 * (size_t)m->indices[3 * t + j];
}

/* ------------------------------------------------------------------ formats and conventions */

/* An asymmetric triangle: OBJ UV corners (0,0), (1,0), (0,1) must become (0,1), (1,1), (0,0). */
static void test_obj_uv_flip(void **state)
{
    (void)state;
    mb_mesh m;
    load_ok(write_text("flip.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n"), &m);
    assert_int_equal(m.triangle_count, 1);
    assert_int_equal(m.vertex_count, 3);
    assert_non_null(m.uvs);
    const float want[6] = {0, 1, 1, 1, 0, 0};
    for (int i = 0; i < 6; ++i)
        assert_float_equal(m.uvs[i], want[i], 0.0f);
    assert_int_equal(m.indices[0], 0);
    assert_int_equal(m.indices[1], 1);
    assert_int_equal(m.indices[2], 2);
    assert_int_equal(m.polygons_split, 0);
    mb_mesh_free(&m);
}

/* skip_uvs (a high poly's load): no UVs, every other array as a full load gives it, for OBJ
 * (whose vt lines are passed over unparsed, even a malformed one) and the other readers; with
 * require_uvs the UVs are read and checked as ever. */
static void test_skip_uvs(void **state)
{
    (void)state;
    const char *obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                      "vn 0 0 1\nf 1/1/1 2/2/1 3/3/1 4/4/1\n";
    const char *path = write_text("skip.obj", obj);
    mb_mesh full, skipped;
    load_ok(path, &full);
    mb_load_options lo = {.skip_uvs = 1};
    mb_error err = {{0}};
    assert_int_equal(mb_mesh_load(path, &lo, &skipped, &err), MB_OK);
    assert_null(skipped.uvs);
    assert_non_null(full.uvs);
    assert_int_equal(skipped.vertex_count, full.vertex_count);
    assert_int_equal(skipped.triangle_count, full.triangle_count);
    assert_memory_equal(skipped.positions, full.positions, 3 * full.vertex_count * sizeof(double));
    assert_memory_equal(skipped.indices, full.indices, 3 * full.triangle_count * sizeof(uint32_t));
    assert_memory_equal(skipped.normals, full.normals, 3 * full.vertex_count * sizeof(float));
    mb_mesh_free(&skipped);
    mb_mesh_free(&full);

    const char *bad = write_text("skip_bad_vt.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt x y\nvt 1 0\nvt 0 1\n"
                                                    "f 1/1 2/2 3/3\n");
    assert_int_equal(mb_mesh_load(bad, &lo, &skipped, &err), MB_OK);
    assert_null(skipped.uvs);
    mb_mesh_free(&skipped);
    expect_input_error(bad, 0, "texture coordinate");
    mb_load_options need = {.skip_uvs = 1, .require_uvs = 1};
    assert_int_equal(mb_mesh_load(path, &need, &skipped, &err), MB_OK);
    assert_non_null(skipped.uvs);
    mb_mesh_free(&skipped);

    const char *off = write_text("skip.off", "STOFF\n3 1 0\n0 0 0 0 0\n1 0 0 1 0\n0 1 0 0 1\n3 0 1 2\n");
    assert_int_equal(mb_mesh_load(off, &lo, &skipped, &err), MB_OK);
    assert_null(skipped.uvs);
    assert_int_equal(skipped.triangle_count, 1);
    mb_mesh_free(&skipped);
}

/* A quad and a pentagon whose UVs equal their XY position: every triangle corner after the split
 * must carry its own vertex's UV (the stock TriMesh importer scrambles these). */
static void test_obj_polygons_triangulated(void **state)
{
    (void)state;
    const char *obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                      "v 2 0 0\nv 3 0 0\nv 3.5 0.5 0\nv 3 1 0\nv 2 1 0\n"
                      "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 2 0\nvt 3 0\nvt 3.5 0.5\nvt 3 1\nvt 2 1\n"
                      "f 1/1 2/2 3/3 4/4\nf 5/5 6/6 7/7 8/8 9/9\n";
    mb_mesh m;
    load_ok(write_text("polys.obj", obj), &m);
    assert_int_equal(m.triangle_count, 2 + 3);
    assert_int_equal(m.polygons_split, 2);
    assert_int_equal(m.vertex_count, 9);
    for (size_t t = 0; t < m.triangle_count; ++t)
        for (int j = 0; j < 3; ++j) {
            const double *p = corner_pos(&m, t, j);
            assert_float_equal(corner_uv(&m, t, j)[0], (float)p[0], 1e-6f);
            assert_float_equal(corner_uv(&m, t, j)[1], 1.0f - (float)p[1], 1e-6f);
        }
    mb_mesh_stats s;
    mb_error err;
    assert_int_equal(mb_mesh_compute_stats(&m, &s, &err), MB_OK);
    assert_int_equal(s.boundary_edges, 4 + 5);
    mb_mesh_free(&m);
}

/* Two triangles share vertices 2 and 3 but use different vt there (a UV seam): per-corner UVs
 * must keep both values for the same vertex. */
static void test_obj_seam_keeps_corner_uvs(void **state)
{
    (void)state;
    const char *obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                      "vt 0.1 0.1\nvt 0.4 0.1\nvt 0.4 0.4\nvt 0.6 0.6\nvt 0.9 0.6\nvt 0.6 0.9\n"
                      "f 1/1 2/2 3/3\nf 1/4 3/5 4/6\n";
    mb_mesh m;
    load_ok(write_text("seam.obj", obj), &m);
    assert_int_equal(m.triangle_count, 2);
    assert_int_equal(m.vertex_count, 4);
    const float want[2][6] = {{0.1f, 0.9f, 0.4f, 0.9f, 0.4f, 0.6f}, {0.6f, 0.4f, 0.9f, 0.4f, 0.6f, 0.1f}};
    for (int t = 0; t < 2; ++t)
        for (int i = 0; i < 6; ++i)
            assert_float_equal(m.uvs[6 * t + i], want[t][i], 1e-6f);
    /* vertex 0 (index 0 in both triangles) has two different UVs */
    assert_int_equal(m.indices[0], m.indices[3]);
    assert_true(fabsf(m.uvs[0] - m.uvs[6]) > 0.4f);
    mb_mesh_free(&m);
}

static void test_obj_normals_unit_and_repaired(void **state)
{
    (void)state;
    /* The fourth vertex has no normal in the file: it must still get a unit one. */
    const char *obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 0 0 2\n"
                      "f 1//1 2//1 3//1\nf 2 4 3\n";
    mb_mesh m;
    load_ok(write_text("normals.obj", obj), &m);
    assert_non_null(m.normals);
    for (size_t v = 0; v < m.vertex_count; ++v) {
        const float *n = m.normals + 3 * v;
        assert_float_equal(n[0] * n[0] + n[1] * n[1] + n[2] * n[2], 1.0f, 1e-5f);
        assert_float_equal(n[2], 1.0f, 1e-5f);
    }
    mb_mesh_free(&m);
}

static void test_extension_case_insensitive(void **state)
{
    (void)state;
    mb_mesh m;
    load_ok(write_text("UPPER.OBJ", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), &m);
    assert_int_equal(m.triangle_count, 1);
    assert_null(m.uvs);
    mb_mesh_free(&m);
}

static void test_ply_ascii_colors_and_vertex_uvs(void **state)
{
    (void)state;
    const char *ply = "ply\nformat ascii 1.0\ncomment hand-written\nelement vertex 4\n"
                      "property float x\nproperty float y\nproperty float z\n"
                      "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n"
                      "property float u\nproperty float v\n"
                      "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                      "0 0 0 255 0 0 255 0 0\n1 0 0 0 255 0 128 1 0\n1 1 0 0 0 255 255 1 1\n"
                      "0 1 0 51 102 153 255 0 0.25\n4 0 1 2 3\n";
    mb_mesh m;
    load_ok(write_text("colors.ply", ply), &m);
    assert_int_equal(m.vertex_count, 4);
    assert_int_equal(m.triangle_count, 2);
    assert_int_equal(m.polygons_split, 1);
    assert_non_null(m.colors);
    const float want[4][4] = {{1, 0, 0, 1}, {0, 1, 0, 128 / 255.0f}, {0, 0, 1, 1}, {0.2f, 0.4f, 0.6f, 1}};
    for (int v = 0; v < 4; ++v)
        for (int c = 0; c < 4; ++c)
            assert_float_equal(m.colors[4 * v + c], want[v][c], 1e-6f);
    /* vertex UVs become per-corner UVs, v flipped */
    assert_non_null(m.uvs);
    for (size_t t = 0; t < m.triangle_count; ++t)
        for (int j = 0; j < 3; ++j) {
            uint32_t v = m.indices[3 * t + j];
            const float vu[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 0.25f}};
            assert_float_equal(corner_uv(&m, t, j)[0], vu[v][0], 1e-6f);
            assert_float_equal(corner_uv(&m, t, j)[1], 1.0f - vu[v][1], 1e-6f);
        }
    mb_mesh_free(&m);
}

/* Binary little-endian PLY: float xyz, uchar rgb, faces as uchar count + int indices. */
static size_t make_binary_ply(unsigned char *buf, size_t cap, float nan_at_x)
{
    const char *header = "ply\nformat binary_little_endian 1.0\nelement vertex 4\n"
                         "property float x\nproperty float y\nproperty float z\n"
                         "property uchar red\nproperty uchar green\nproperty uchar blue\n"
                         "element face 2\nproperty list uchar int vertex_indices\nend_header\n";
    size_t n = strlen(header);
    assert_true(n + 4 * 15 + 2 * 13 <= cap);
    memcpy(buf, header, n);
    const float p[4][3] = {{nan_at_x, 0, 0}, {1, 0, 0}, {1, 1, 0.5f}, {0, 1, 0}};
    for (int v = 0; v < 4; ++v) {
        memcpy(buf + n, p[v], 12);
        n += 12;
        buf[n++] = (unsigned char)(60 * v);
        buf[n++] = 7;
        buf[n++] = 255;
    }
    const int32_t f[2][3] = {{0, 1, 2}, {0, 2, 3}};
    for (int t = 0; t < 2; ++t) {
        buf[n++] = 3;
        memcpy(buf + n, f[t], 12);
        n += 12;
    }
    return n;
}

static void test_ply_binary(void **state)
{
    (void)state;
    unsigned char buf[1024];
    size_t n = make_binary_ply(buf, sizeof buf, 0.0f);
    mb_mesh m;
    load_ok(write_bytes("binary.ply", buf, n), &m);
    assert_int_equal(m.vertex_count, 4);
    assert_int_equal(m.triangle_count, 2);
    assert_null(m.uvs);
    assert_non_null(m.colors);
    assert_float_equal(m.positions[3 * 2 + 2], 0.5, 0.0);
    assert_int_equal(m.indices[3], 0);
    assert_int_equal(m.indices[4], 2);
    assert_int_equal(m.indices[5], 3);
    for (int v = 0; v < 4; ++v) {
        assert_float_equal(m.colors[4 * v + 0], 60 * v / 255.0f, 1e-6f);
        assert_float_equal(m.colors[4 * v + 1], 7 / 255.0f, 1e-6f);
        assert_float_equal(m.colors[4 * v + 3], 1.0f, 0.0f);
    }
    mb_mesh_free(&m);
}

static void test_off_quad_and_st(void **state)
{
    (void)state;
    mb_mesh m;
    load_ok(write_text("quad.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n"), &m);
    assert_int_equal(m.triangle_count, 2);
    assert_int_equal(m.polygons_split, 1);
    assert_null(m.uvs);
    mb_mesh_free(&m);

    load_ok(write_text("st.off", "STOFF\n3 1 0\n0 0 0 0 0\n1 0 0 1 0\n0 1 0 0 1\n3 0 1 2\n"), &m);
    assert_non_null(m.uvs);
    const float want[6] = {0, 1, 1, 1, 0, 0};
    for (int i = 0; i < 6; ++i)
        assert_float_equal(m.uvs[i], want[i], 1e-6f);
    mb_mesh_free(&m);
}

static const char *stl_ascii =
    "solid two\n"
    "facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 1 0\n endloop\nendfacet\n"
    "facet normal 0 0 1\n outer loop\n  vertex 1 0 0\n  vertex 1 1 0\n  vertex 0 1 0\n endloop\nendfacet\n"
    "endsolid two\n";

static size_t make_binary_stl(unsigned char *buf)
{
    memset(buf, 0, 84);
    memcpy(buf, "binary stl written by mesh_load.c", 33);
    uint32_t n = 2;
    memcpy(buf + 80, &n, 4);
    const float tri[2][12] = {{0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1, 0}};
    size_t o = 84;
    for (int t = 0; t < 2; ++t) {
        memcpy(buf + o, tri[t], 48);
        memset(buf + o + 48, 0, 2);
        o += 50;
    }
    return o;
}

static void test_stl_ascii_and_binary(void **state)
{
    (void)state;
    mb_mesh m;
    load_ok(write_text("two.stl", stl_ascii), &m);
    assert_int_equal(m.triangle_count, 2);
    assert_int_equal(m.vertex_count, 4); /* the reader merges equal positions */
    mb_mesh_free(&m);

    unsigned char buf[200];
    size_t n = make_binary_stl(buf);
    assert_int_equal(n, 184);
    load_ok(write_bytes("two_binary.stl", buf, n), &m);
    assert_int_equal(m.triangle_count, 2);
    assert_int_equal(m.vertex_count, 4);
    mb_mesh_free(&m);
}

/* Three triangles on one edge: a halfedge mesh can take two; the third is counted by the stats,
 * the loader keeps the file's vertices as they are, and nothing is printed. */
static void test_nonmanifold_counted_silently(void **state)
{
    (void)state;
    const char *obj = "v 0 0 0\nv 1 0 0\nv 0.5 1 0\nv 0.5 -1 0\nv 0.5 0 1\n"
                      "f 1 2 3\nf 2 1 4\nf 1 2 5\n";
    mb_mesh m;
    mb_mesh_stats s;
    mb_result r;
    long printed = load_capturing_output(write_text("nonmanifold.obj", obj), &m, &s, &r);
    assert_int_equal(r, MB_OK);
    assert_int_equal(printed, 0);
    assert_int_equal(m.triangle_count, 3);
    assert_int_equal(m.vertex_count, 5);
    assert_int_equal(s.nonmanifold_faces, 1);
    assert_int_equal(s.nonmanifold_edges, 1);
    assert_int_equal(s.boundary_edges, 6);
    mb_mesh_free(&m);

    /* A manifold mesh reports none. */
    printed = load_capturing_output(write_text("manifold.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n"),
                                    &m, &s, &r);
    assert_int_equal(r, MB_OK);
    assert_int_equal(printed, 0);
    assert_int_equal(s.nonmanifold_faces, 0);
    mb_mesh_free(&m);

    /* The same through PLY. */
    const char *ply = "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\n"
                      "property float z\nelement face 3\nproperty list uchar int vertex_indices\nend_header\n"
                      "0 0 0\n1 0 0\n0.5 1 0\n0.5 -1 0\n0.5 0 1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n";
    printed = load_capturing_output(write_text("nonmanifold.ply", ply), &m, &s, &r);
    assert_int_equal(r, MB_OK);
    assert_int_equal(printed, 0);
    assert_int_equal(m.triangle_count, 3);
    assert_int_equal(s.nonmanifold_faces, 1);
    mb_mesh_free(&m);
}

/* ------------------------------------------------------------------ round trips */

/* Two triangles with a UV seam at the shared edge, normals and colours. */
static void make_seam_mesh(mb_mesh *m)
{
    mb_error err;
    assert_int_equal(mb_mesh_alloc(m, 4, 2, 1, 1, 1, &err), MB_OK);
    const double p[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0.25, 0, 1, -0.5};
    memcpy(m->positions, p, sizeof p);
    const uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
    memcpy(m->indices, idx, sizeof idx);
    const float uv[12] = {0.1f, 0.2f, 0.3f, 0.2f, 0.3f, 0.4f, 0.6f, 0.6f, 0.9f, 0.9f, 0.6f, 0.9f};
    memcpy(m->uvs, uv, sizeof uv);
    for (int v = 0; v < 4; ++v) {
        m->normals[3 * v + 2] = 1.0f;
        m->colors[4 * v + 0] = v / 3.0f;
        m->colors[4 * v + 1] = 0.5f;
        m->colors[4 * v + 2] = 1.0f;
        m->colors[4 * v + 3] = 1.0f;
    }
}

/* Compares per corner (indices may change when a writer splits vertices at seams). */
static void expect_same_corners(const mb_mesh *a, const mb_mesh *b, int with_uvs, int with_colors, float color_tol)
{
    assert_int_equal(a->triangle_count, b->triangle_count);
    for (size_t t = 0; t < a->triangle_count; ++t)
        for (int j = 0; j < 3; ++j) {
            for (int c = 0; c < 3; ++c)
                assert_float_equal(corner_pos(a, t, j)[c], corner_pos(b, t, j)[c], 1e-6);
            if (with_uvs) {
                assert_float_equal(corner_uv(a, t, j)[0], corner_uv(b, t, j)[0], 1e-6f);
                assert_float_equal(corner_uv(a, t, j)[1], corner_uv(b, t, j)[1], 1e-6f);
            }
            if (with_colors)
                for (int c = 0; c < 3; ++c)
                    assert_float_equal(a->colors[4 * a->indices[3 * t + j] + c],
                                       b->colors[4 * b->indices[3 * t + j] + c], color_tol);
        }
}

static void round_trip(const char *name, int with_colors, float color_tol)
{
    mb_mesh m, back;
    make_seam_mesh(&m);
    mb_error err = {{0}};
    const char *p = mb_test_path(name);
    mb_result r = mb_mesh_save(p, &m, &err);
    if (r != MB_OK)
        print_error("save %s: %s\n", p, err.message);
    assert_int_equal(r, MB_OK);
    load_ok(p, &back);
    assert_non_null(back.uvs);
    assert_non_null(back.normals);
    expect_same_corners(&m, &back, 1, with_colors, color_tol);
    if (with_colors)
        assert_non_null(back.colors);
    else
        assert_null(back.colors); /* OBJ has no vertex colours */
    for (size_t v = 0; v < back.vertex_count; ++v)
        assert_float_equal(back.normals[3 * v + 2], 1.0f, 1e-6f);
    /* no temporary file is left next to the output */
    assert_int_equal(mb_test_temp_files(mb_test_scratch()), 0);
    mb_mesh_free(&m);
    mb_mesh_free(&back);
}

static void test_round_trip_obj(void **state) { (void)state; round_trip("trip.obj", 0, 0); }
static void test_round_trip_ply(void **state) { (void)state; round_trip("trip.ply", 1, 0.5f / 255 + 1e-6f); }
static void test_round_trip_off(void **state) { (void)state; round_trip("trip.off", 1, 0.5f / 255 + 1e-6f); }

static void test_round_trip_stl(void **state)
{
    (void)state;
    mb_mesh m, back;
    make_seam_mesh(&m);
    mb_error err = {{0}};
    const char *p = mb_test_path("trip.stl");
    assert_int_equal(mb_mesh_save(p, &m, &err), MB_OK);
    load_ok(p, &back);
    expect_same_corners(&m, &back, 0, 0, 0);
    assert_int_equal(back.vertex_count, 4);
    mb_mesh_free(&m);
    mb_mesh_free(&back);
}

/* A saved non-manifold mesh (three triangles on one edge) comes back with all its triangles. */
static void test_round_trip_nonmanifold(void **state)
{
    (void)state;
    mb_mesh m, back;
    mb_error err = {{0}};
    assert_int_equal(mb_mesh_alloc(&m, 5, 3, 0, 0, 0, &err), MB_OK);
    const double p[15] = {0, 0, 0, 1, 0, 0, 0.5, 1, 0, 0.5, -1, 0, 0.5, 0, 1};
    const uint32_t idx[9] = {0, 1, 2, 1, 0, 3, 0, 1, 4};
    memcpy(m.positions, p, sizeof p);
    memcpy(m.indices, idx, sizeof idx);
    const char *path = mb_test_path("nm_trip.ply");
    assert_int_equal(mb_mesh_save(path, &m, &err), MB_OK);
    load_ok(path, &back);
    expect_same_corners(&m, &back, 0, 0, 0);
    mb_mesh_free(&m);
    mb_mesh_free(&back);
}

/* OBJ (bottom-left origin) and glTF (top-left) meet in one internal convention: the asymmetric
 * triangle keeps its internal UVs through a .glb written and read by the glTF shim. */
static void test_cross_format_uv_convention(void **state)
{
    (void)state;
    mb_mesh m, back;
    load_ok(write_text("cross.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n"), &m);
    mb_error err = {{0}};
    const char *p = mb_test_path("cross.glb");
    mb_result r = mb_mesh_save(p, &m, &err);
    if (r != MB_OK)
        print_error("save %s: %s\n", p, err.message);
    assert_int_equal(r, MB_OK);
    load_ok(p, &back);
    expect_same_corners(&m, &back, 1, 0, 0);
    assert_float_equal(corner_uv(&back, 0, 2)[1], 0.0f, 1e-6f); /* OBJ v = 1 is the top row */
    mb_mesh_free(&m);
    mb_mesh_free(&back);
}

static void test_save_errors(void **state)
{
    (void)state;
    mb_mesh m;
    make_seam_mesh(&m);
    mb_error err = {{0}};
    const char *p = mb_test_path("out.xyz");
    assert_int_equal(mb_mesh_save(p, &m, &err), MB_ERR_USAGE);
    assert_non_null(strstr(err.message, p));
    p = mb_test_path("no-such-dir/out.obj");
    assert_int_equal(mb_mesh_save(p, &m, &err), MB_ERR_OUTPUT);
    assert_non_null(strstr(err.message, p));
    mb_mesh_free(&m);
}

/* ------------------------------------------------------------------ part folders */

/* A folder of a PLY (no parts, no normals) and an OBJ (faces before its first o, then two o
 * parts, with normals): the files in name order, the PLY one part named by its stem, the OBJ's
 * unnamed faces by its stem, its o parts by their names; the PLY gets its smooth normals; a
 * hidden file is passed over, a symbolic link refused naming it. */
static void test_folder_parts(void **state)
{
    (void)state;
    mkdir(mb_test_path("parts"), 0777);
    write_text("parts/b.obj", "v 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1\nvn 0 0 1\nf 1//1 2//1 3//1\no x\n"
                              "f 2//1 4//1 3//1\no y\nf 1//1 2//1 4//1\n");
    write_text("parts/a.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                              "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                              "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
    write_text("parts/.hidden.txt", "not read\n");
    mb_mesh m;
    mb_error err = {{0}};
    assert_int_equal(mb_mesh_load(mb_test_path("parts"), NULL, &m, &err), MB_OK);
    assert_int_equal(m.triangle_count, 4);
    assert_int_equal(m.part_count, 4);
    const char *names[] = {"a", "b", "x", "y"};
    for (int t = 0; t < 4; ++t) {
        assert_string_equal(m.parts[m.triangle_parts[t]].name, names[t]);
        assert_int_equal(m.triangle_parts[t], (uint32_t)t);
    }
    assert_int_equal(m.indices[3], 3); /* the OBJ's vertices follow the PLY's three */
    assert_non_null(m.normals);
    assert_true(fabsf(m.normals[2] - 1.0f) < 1e-6f);
    mb_mesh_free(&m);
    assert_int_equal(symlink(mb_test_path("parts/a.ply"), mb_test_path("parts/c.ply")), 0);
    expect_input_error(mb_test_path("parts"), 0, "parts/c.ply: is a symbolic link");
}

/* ------------------------------------------------------------------ bad input */

static void test_errors_files(void **state)
{
    (void)state;
    expect_input_error(mb_test_path("missing.obj"), 0, "cannot open");
    /* A folder is a part folder (one mesh file a part): an empty one, or one holding a file
     * that is no mesh, is refused naming that. */
    mkdir(mb_test_path("dir.obj"), 0777);
    expect_input_error(mb_test_path("dir.obj"), 0, "is a directory with no mesh files in it");
    write_text("dir.obj/readme.txt", "parts\n");
    expect_input_error(mb_test_path("dir.obj"), 0, "dir.obj/readme.txt: is not a mesh file");
    expect_input_error(write_text("mesh.xyz", "v 0 0 0\n"), 0, "unknown mesh format");
    expect_input_error(write_text("noextension", "v 0 0 0\n"), 0, "unknown mesh format");
    expect_input_error(write_text("empty.obj", ""), 0, "empty");
    expect_input_error(write_text("empty.ply", ""), 0, "empty");
    expect_input_error(write_text("empty.stl", ""), 0, "empty");
}

static void test_errors_garbage(void **state)
{
    (void)state;
    unsigned char junk[4096];
    uint32_t h = 12345;
    for (size_t i = 0; i < sizeof junk; ++i) {
        h = h * 1664525u + 1013904223u;
        junk[i] = (unsigned char)(h >> 24);
    }
    expect_input_error(write_bytes("junk.ply", junk, sizeof junk), 0, NULL);
    expect_input_error(write_bytes("junk.obj", junk, sizeof junk), 0, NULL);
    expect_input_error(write_bytes("junk.off", junk, sizeof junk), 0, NULL);
    expect_input_error(write_bytes("junk.stl", junk, sizeof junk), 0, NULL);
    expect_input_error(write_text("words.obj", "this is not a mesh\nat all\n"), 0, "no triangles");
    expect_input_error(write_text("badheader.ply", "ply\nformat ascii 1.0\nelement vertex x\nend_header\n"), 0,
                       "PLY");
    /* A header promising four billion vertices must neither allocate them nor succeed. */
    expect_input_error(write_text("huge.ply", "ply\nformat ascii 1.0\nelement vertex 4000000000\n"
                                              "property float x\nproperty float y\nproperty float z\n"
                                              "element face 1\nproperty list uchar int vertex_indices\n"
                                              "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
                       0, "truncated");
}

/* Inputs that crashed, aborted or exhausted memory inside OpenMesh's readers, which maskbake used
 * before it had its own (found by mutating the files above): each stays an error. */
static void test_errors_reader_traps(void **state)
{
    (void)state;
    /* property before any element: OpenMesh indexed an empty element list (SIGSEGV) */
    expect_input_error(write_text("prop_first.ply", "ply\nformat ascii 1.0\nproperty float x\nelement vertex 1\n"
                                                    "end_header\n0\n"),
                       0, "property before any element");
    /* no end_header / unreadable version: OpenMesh's header loop never ended */
    expect_input_error(write_text("no_end.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"), 0,
                       "end_header");
    expect_input_error(write_text("version.ply", "ply\nformat ascii one\nelement vertex 0\nend_header\n"), 0,
                       "format");
    /* a corner without a vertex index: OpenMesh's OBJ reader asserted (abort) */
    expect_input_error(write_text("corner.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf /1 2/1 3/1\n"), 0, "corner");
    /* an unparsable "v" line: OpenMesh skipped it and shifted every later index */
    expect_input_error(write_text("nan.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\n"), 0, "not a number");
    /* a face claiming four billion corners: OpenMesh pushed handles until memory ran out */
    expect_input_error(write_text("corners.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4000000000 0 1 2\n"), 0,
                       "truncated");
    expect_input_error(write_text("corners.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                                 "property float y\nproperty float z\nelement face 1\n"
                                                 "property list uchar int vertex_indices\nend_header\n"
                                                 "0 0 0\n1 0 0\n0 1 0\n4000000000 0 1 2\n"),
                       0, "truncated");
}

static void test_errors_truncated(void **state)
{
    (void)state;
    unsigned char buf[1024];
    size_t n = make_binary_ply(buf, sizeof buf, 0.0f);
    expect_input_error(write_bytes("cut1.ply", buf, n - 1), 0, "truncated");
    expect_input_error(write_bytes("cut2.ply", buf, n - 20), 0, "truncated");
    expect_input_error(write_bytes("cut3.ply", buf, n - 2 * 13 - 30), 0, "truncated");

    unsigned char stl[200];
    size_t s = make_binary_stl(stl);
    expect_input_error(write_bytes("cut1.stl", stl, s - 1), 0, "truncated");
    expect_input_error(write_bytes("cut2.stl", stl, 84 + 50 + 10), 0, "truncated");
    expect_input_error(write_bytes("cut3.stl", stl, 40), 0, "truncated");

    /* ASCII files cut inside the last face: the reader repeats the previous face, we do not. */
    const char *ply = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                      "property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n"
                      "0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2";
    expect_input_error(write_text("cut_ascii.ply", ply), 0, "truncated");
    expect_input_error(write_text("cut_ascii2.ply", "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\n"
                                                     "property float y\nproperty float z\nelement face 2\n"
                                                     "property list uchar int vertex_indices\nend_header\n"
                                                     "0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n"),
                       0, "truncated");
    expect_input_error(write_text("cut.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n"), 0, "truncated");
    expect_input_error(write_text("cut2.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n"), 0, "truncated");
}

static void test_errors_content(void **state)
{
    (void)state;
    unsigned char buf[1024];
    size_t n = make_binary_ply(buf, sizeof buf, NAN);
    expect_input_error(write_bytes("nan.ply", buf, n), 0, "non-finite");
    n = make_binary_ply(buf, sizeof buf, INFINITY);
    expect_input_error(write_bytes("inf.ply", buf, n), 0, "non-finite");

    expect_input_error(write_text("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 9//1\n"), 0,
                       "out of range");
    expect_input_error(write_text("vt_range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nf 1/1 2/2 3/7\n"), 0,
                       "texture coordinate");
    expect_input_error(write_text("range.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                               "property float y\nproperty float z\nelement face 1\n"
                                               "property list uchar int vertex_indices\nend_header\n"
                                               "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"),
                       0, "out of range");
    expect_input_error(write_text("range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"), 0, "out of range");
    expect_input_error(write_text("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"), 0, "no triangles");
    expect_input_error(write_text("points.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                                "property float y\nproperty float z\nend_header\n"
                                                "0 0 0\n1 0 0\n0 1 0\n"),
                       0, "no triangles");

    /* A low poly without UVs is an error only when UVs are required. */
    const char *low = write_text("low_no_uv.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    expect_input_error(low, 1, "UV");
    mb_mesh m;
    load_ok(low, &m);
    mb_mesh_free(&m);

    /* A UV that is NaN (binary PLY vertex u, v). */
    const char *header = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
                         "property float y\nproperty float z\nproperty float u\nproperty float v\n"
                         "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
    size_t h = strlen(header);
    memcpy(buf, header, h);
    const float vtx[3][5] = {{0, 0, 0, 0, 0}, {1, 0, 0, 1, 0}, {0, 1, 0, NAN, 1}};
    memcpy(buf + h, vtx, sizeof vtx);
    h += sizeof vtx;
    buf[h++] = 3;
    const int32_t f[3] = {0, 1, 2};
    memcpy(buf + h, f, sizeof f);
    h += sizeof f;
    expect_input_error(write_bytes("nan_uv.ply", buf, h), 0, "UV");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_obj_uv_flip),
        cmocka_unit_test(test_skip_uvs),
        cmocka_unit_test(test_obj_polygons_triangulated),
        cmocka_unit_test(test_obj_seam_keeps_corner_uvs),
        cmocka_unit_test(test_obj_normals_unit_and_repaired),
        cmocka_unit_test(test_extension_case_insensitive),
        cmocka_unit_test(test_ply_ascii_colors_and_vertex_uvs),
        cmocka_unit_test(test_ply_binary),
        cmocka_unit_test(test_off_quad_and_st),
        cmocka_unit_test(test_stl_ascii_and_binary),
        cmocka_unit_test(test_nonmanifold_counted_silently),
        cmocka_unit_test(test_round_trip_obj),
        cmocka_unit_test(test_round_trip_ply),
        cmocka_unit_test(test_round_trip_off),
        cmocka_unit_test(test_round_trip_stl),
        cmocka_unit_test(test_round_trip_nonmanifold),
        cmocka_unit_test(test_cross_format_uv_convention),
        cmocka_unit_test(test_save_errors),
        cmocka_unit_test(test_folder_parts),
        cmocka_unit_test(test_errors_files),
        cmocka_unit_test(test_errors_garbage),
        cmocka_unit_test(test_errors_reader_traps),
        cmocka_unit_test(test_errors_truncated),
        cmocka_unit_test(test_errors_content),
    };
    return cmocka_run_group_tests(tests, setup_dir, teardown_dir);
}
