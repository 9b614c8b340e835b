/* mesh_readers.c - the format variants of maskbake's OBJ, PLY, OFF and STL readers, on files
 * generated here: OBJ per-corner normals (vertex splits at hard edges), mtllib/usemtl with the
 * PBR extension, relative indices, references to missing elements with their line, exact
 * double positions at georeferenced offsets, identical results for any thread count; PLY UV
 * and colour variants, face texcoords, tristrips, big-endian bodies, any property order and
 * type, skipped elements; OFF comments and headers; and the number parser against strtod. */
#define _XOPEN_SOURCE 700
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "maskbake.h"
#include "mesh/reader.h"
#include "test_util.h"

static int setup(void **state)
{
    (void)state;
    return mb_test_scratch_dir("mesh-readers") ? 0 : -1;
}

static const char *text(const char *name, const char *content) { return mb_test_write_text(mb_test_path(name), content); }

/* Loads with that many OBJ reader threads (0: the default), asserting success. */
static void load_threads(const char *path, int threads, mb_mesh *m)
{
    mb_error err = {{0}};
    mb_load_options o = {.threads = threads};
    mb_result r = mb_mesh_load(path, &o, m, &err);
    if (r != MB_OK)
        print_error("load %s: %s\n", path, err.message);
    assert_int_equal(r, MB_OK);
}

static void load_ok(const char *path, mb_mesh *m) { load_threads(path, 0, m); }

/* A load that must fail with MB_ERR_INPUT and a message holding each given fragment. */
static void expect_error(const char *path, const char *fragment, const char *fragment2)
{
    mb_mesh m;
    mb_error err = {{0}};
    mb_result r = mb_mesh_load(path, NULL, &m, &err);
    if (r != MB_ERR_INPUT || !strstr(err.message, fragment) || (fragment2 && !strstr(err.message, fragment2)))
        print_error("load %s: result %d, '%s' (wanted '%s' and '%s')\n", path, r, err.message, fragment,
                    fragment2 ? fragment2 : "");
    assert_int_equal(r, MB_ERR_INPUT);
    assert_non_null(strstr(err.message, fragment));
    if (fragment2)
        assert_non_null(strstr(err.message, fragment2));
    assert_null(strchr(err.message, '\n'));
    static const mb_mesh zero;
    assert_memory_equal(&m, &zero, sizeof m);
}

/* "<path>:<line>:" as the readers write it. */
static const char *at_line(const char *path, int line)
{
    static char buf[1200];
    snprintf(buf, sizeof buf, "%s:%d:", path, line);
    return buf;
}

static const float *vnormal(const mb_mesh *m, size_t t, int j) { return m->normals + 3 * (size_t)m->indices[3 * t + j]; }
static const double *vpos(const mb_mesh *m, size_t t, int j) { return m->positions + 3 * (size_t)m->indices[3 * t + j]; }

/* Same counts and the same bits in every array. */
static void expect_same_mesh(const mb_mesh *a, const mb_mesh *b)
{
    assert_int_equal(a->vertex_count, b->vertex_count);
    assert_int_equal(a->triangle_count, b->triangle_count);
    assert_int_equal(a->material_count, b->material_count);
    assert_int_equal(a->polygons_split, b->polygons_split);
    assert_memory_equal(a->positions, b->positions, 3 * a->vertex_count * sizeof(double));
    assert_memory_equal(a->indices, b->indices, 3 * a->triangle_count * sizeof(uint32_t));
    assert_int_equal(!a->normals, !b->normals);
    assert_int_equal(!a->colors, !b->colors);
    assert_int_equal(!a->uvs, !b->uvs);
    assert_int_equal(!a->triangle_materials, !b->triangle_materials);
    if (a->normals)
        assert_memory_equal(a->normals, b->normals, 3 * a->vertex_count * sizeof(float));
    if (a->colors)
        assert_memory_equal(a->colors, b->colors, 4 * a->vertex_count * sizeof(float));
    if (a->uvs)
        assert_memory_equal(a->uvs, b->uvs, 6 * a->triangle_count * sizeof(float));
    if (a->triangle_materials)
        assert_memory_equal(a->triangle_materials, b->triangle_materials, a->triangle_count * sizeof(uint32_t));
    if (a->materials)
        assert_memory_equal(a->materials, b->materials, a->material_count * sizeof(mb_material));
}

/* ------------------------------------------------------------------ OBJ normals */

/* The unit cube as a flat-shaded export writes it: 8 positions, one normal per face. */
static const char *hard_cube_obj =
    "# hard-edged cube\n"
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
    "vn 0 0 -1\nvn 0 0 1\nvn 0 -1 0\nvn 0 1 0\nvn -1 0 0\nvn 1 0 0\n"
    "s off\n"
    "f 1//1 4//1 3//1 2//1\nf 5//2 6//2 7//2 8//2\nf 1//3 2//3 6//3 5//3\n"
    "f 4//4 8//4 7//4 3//4\nf 1//5 5//5 8//5 4//5\nf 2//6 3//6 7//6 6//6\n";

static void test_obj_hard_edges_split_vertices(void **state)
{
    (void)state;
    mb_mesh m;
    load_ok(text("hard.obj", hard_cube_obj), &m);
    assert_int_equal(m.triangle_count, 12);
    assert_int_equal(m.polygons_split, 6);
    /* each corner of the cube meets three faces: the file's vertex plus two splits */
    assert_int_equal(m.vertex_count, 8 + 16);
    assert_non_null(m.normals);
    for (size_t t = 0; t < m.triangle_count; ++t) {
        /* every corner carries its own face's normal: the cross product's direction */
        const double *p0 = vpos(&m, t, 0), *p1 = vpos(&m, t, 1), *p2 = vpos(&m, t, 2);
        double a[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]}, b[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
        double n[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
        for (int j = 0; j < 3; ++j)
            for (int k = 0; k < 3; ++k)
                assert_float_equal(vnormal(&m, t, j)[k], (float)n[k], 0.0f);
    }
    /* the split vertices sit at the file's positions: 24 vertices, 8 distinct positions */
    mb_mesh_stats s;
    mb_error err;
    assert_int_equal(mb_mesh_compute_stats(&m, &s, &err), MB_OK);
    assert_int_equal(s.boundary_edges, 0); /* welded, the cube is closed */
    assert_int_equal(s.nonmanifold_faces, 0);
    mb_mesh_free(&m);
}

/* A flat-shaded export (every face's corners carry one normal) loads, when asked, with its 8
 * vertices whole, no vertex normals and each triangle's normal as the file gave it, even one
 * turned over; corners of one face that disagree keep the general split path. */
static void test_obj_flat_shading(void **state)
{
    (void)state;
    mb_error err = {{0}};
    mb_load_options flat = {.flat_shading = 1};
    mb_mesh m;
    char turned[1024];
    assert_true(strlen(hard_cube_obj) < sizeof turned);
    strcpy(turned, hard_cube_obj);
    char *bottom = strstr(turned, "vn 0 0 -1");
    assert_non_null(bottom);
    memcpy(bottom, "vn 0 0  1", 9); /* the first face's normal, turned into the cube */
    assert_int_equal(mb_mesh_load(text("flat.obj", turned), &flat, &m, &err), MB_OK);
    assert_int_equal(m.triangle_count, 12);
    assert_int_equal(m.vertex_count, 8);
    assert_null(m.normals);
    assert_non_null(m.face_normals);
    for (size_t t = 0; t < m.triangle_count; ++t) {
        const double *p0 = vpos(&m, t, 0), *p1 = vpos(&m, t, 1), *p2 = vpos(&m, t, 2);
        double a[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]}, b[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
        double n[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
        const float sign = t < 2 ? -1.0f : 1.0f; /* the first face's two triangles: turned */
        for (int k = 0; k < 3; ++k)
            assert_float_equal(m.face_normals[3 * t + k], sign * (float)n[k], 0.0f);
    }
    mb_mesh_stats s;
    assert_int_equal(mb_mesh_compute_stats(&m, &s, &err), MB_OK);
    assert_int_equal(s.boundary_edges, 0);
    mb_mesh_free(&m);

    /* corners of one face that disagree (a smooth patch) */
    assert_int_equal(mb_mesh_load(text("smooth_flag.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
                                                      "vn 0 0 1\nvn 0 0.6 0.8\n"
                                                      "f 1//1 2//1 3//2\nf 2//1 4//1 3//1\n"),
                                  &flat, &m, &err),
                     MB_OK);
    assert_non_null(m.normals);
    assert_null(m.face_normals);
    mb_mesh_free(&m);

    /* without the option a flat export splits as before */
    load_ok(text("flat_plain.obj", hard_cube_obj), &m);
    assert_int_equal(m.vertex_count, 8 + 16);
    assert_null(m.face_normals);
    mb_mesh_free(&m);
}

static void test_obj_smooth_normals_keep_vertices(void **state)
{
    (void)state;
    /* vn 2 and vn 3 are equal values under different indices: no split for vertex 3 */
    mb_mesh m;
    load_ok(text("smooth.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
                               "vn 0 0 1\nvn 0 0.6 0.8\nvn 0 0.6 0.8\nvn 0 0 1\n"
                               "f 1//1 2//4 3//2\nf 2//4 4//1 3//3\n"),
            &m);
    assert_int_equal(m.vertex_count, 4);
    assert_float_equal(m.normals[3 * 2 + 1], 0.6f, 1e-6f);
    assert_float_equal(m.normals[3 * 3 + 2], 1.0f, 1e-6f);
    mb_mesh_free(&m);
}

static void test_obj_vertex_colors_and_w(void **state)
{
    (void)state;
    mb_mesh m;
    load_ok(text("colors.obj", "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nv 1 1 0 1.5\nf 1 2 3\nf 2 4 3\n"), &m);
    assert_non_null(m.colors);
    const float want[4][4] = {{1, 0, 0, 1}, {0, 1, 0, 1}, {0, 0, 1, 1}, {1, 1, 1, 1}}; /* w is not a colour */
    for (int v = 0; v < 4; ++v)
        for (int k = 0; k < 4; ++k)
            assert_float_equal(m.colors[4 * v + k], want[v][k], 0.0f);
    assert_float_equal(m.positions[9], 1.0, 0.0);
    mb_mesh_free(&m);
}

/* ------------------------------------------------------------------ OBJ materials */

static void test_obj_materials(void **state)
{
    (void)state;
    text("pbr.mtl", "# Blender MTL with the PBR extension\n"
                    "newmtl steel\nKd 0.5 0.6 0.7\nPm 1.0\nPr 0.25\nd 0.75  # comment\nNs 250\nmap_Kd steel.png\n\n"
                    "newmtl clay\nKd 0.8\nTr 0.1\nKs spectral x.rfl\n");
    const char *obj = text("mats.obj", "mtllib pbr.mtl\n"
                                       "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
                                       "f 1 2 3\n"            /* before any usemtl: "default" */
                                       "usemtl clay\nf 2 4 3\nf 1 2 4\n"
                                       "usemtl steel\nf 1 3 4\n"
                                       "usemtl clay\nf 3 2 1\n"
                                       "usemtl nowhere\nf 4 3 2\n");
    mb_mesh m;
    load_ok(obj, &m);
    assert_int_equal(m.triangle_count, 6);
    assert_int_equal(m.material_count, 4);
    assert_non_null(m.triangle_materials);
    const uint32_t want[6] = {0, 1, 1, 2, 1, 3};
    for (int t = 0; t < 6; ++t)
        assert_int_equal(m.triangle_materials[t], want[t]);
    assert_string_equal(m.materials[0].name, "default");
    assert_string_equal(m.materials[1].name, "clay");
    assert_string_equal(m.materials[2].name, "steel");
    assert_string_equal(m.materials[3].name, "nowhere");
    const mb_material *steel = &m.materials[2], *clay = &m.materials[1];
    assert_float_equal(steel->base_color[0], 0.5f, 0.0f);
    assert_float_equal(steel->base_color[1], 0.6f, 0.0f);
    assert_float_equal(steel->base_color[2], 0.7f, 0.0f);
    assert_float_equal(steel->base_color[3], 0.75f, 0.0f);
    assert_float_equal(steel->metallic, 1.0f, 0.0f);
    assert_float_equal(steel->roughness, 0.25f, 0.0f);
    assert_float_equal(clay->base_color[0], 0.8f, 0.0f); /* one Kd value is grey */
    assert_float_equal(clay->base_color[2], 0.8f, 0.0f);
    assert_float_equal(clay->base_color[3], 0.9f, 1e-6f);
    assert_float_equal(clay->metallic, 0.0f, 0.0f); /* no Pm: a dielectric */
    assert_float_equal(clay->roughness, 1.0f, 0.0f);
    for (int i = 0; i < 4; i += 3) { /* default and nowhere: no MTL entry */
        assert_float_equal(m.materials[i].base_color[0], 1.0f, 0.0f);
        assert_float_equal(m.materials[i].metallic, 0.0f, 0.0f);
    }
    mb_mesh_free(&m);

    /* A missing MTL leaves the geometry loadable, the names kept; a malformed one is an error
     * naming its own file and line. */
    load_ok(text("lost.obj", "mtllib lost.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n"), &m);
    assert_int_equal(m.material_count, 1);
    assert_string_equal(m.materials[0].name, "a");
    mb_mesh_free(&m);
    const char *bad = text("bad.mtl", "newmtl a\nKd 0.5 zero 0.5\n");
    expect_error(text("badmtl.obj", "mtllib bad.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n"),
                 at_line(bad, 2), "Kd");
}

/* ------------------------------------------------------------------ OBJ indices */

static void test_obj_relative_indices(void **state)
{
    (void)state;
    mb_mesh a, b;
    load_ok(text("abs.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n"
                            "v 1 1 0\nvt 1 1\nf 2/2 4/4 3/3\n"),
            &a);
    load_ok(text("rel.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf -3/-3 -2/-2 -1/-1\n"
                            "v 1 1 0\nvt 1 1\nf -3/-3 -1/-1 -2/-2\n"),
            &b);
    expect_same_mesh(&a, &b);
    mb_mesh_free(&a);
    mb_mesh_free(&b);
}

static void test_obj_missing_references(void **state)
{
    (void)state;
    static const struct {
        const char *name, *obj;
        int line;
        const char *fragment;
    } cases[] = {
        {"no_vt.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n# faces\nf 1/1 2/2 3/3\nf 1/4 2/5 3/6\n", 9,
         "texture coordinate (vt) 4, out of range (the file has 3)"},
        {"no_vn.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//2\n", 5, "normal (vn) 2, out of range"},
        {"no_v.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 3\nf 1 2 4\n", 6, "vertex 4, out of range"},
        {"before.obj", "v 0 0 0\nv 1 0 0\nf -1 -2 -3\n", 3, "out of range"},
        {"mixed.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2 3/1\n", 5, "mix"},
        {"zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", 4, "corner"},
        {"badv.obj", "v 0 0 0\nv 1 0 0\nv 0 1e999 0\nf 1 2 3\n", 3, "finite"},
        {"short.obj", "v 0 0\nf 1 1 1\n", 1, "2 values"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        const char *p = text(cases[i].name, cases[i].obj);
        expect_error(p, at_line(p, cases[i].line), cases[i].fragment);
    }
}

/* ------------------------------------------------------------------ numbers */

static void expect_parsed_like_strtod(const char *s)
{
    double want = strtod(s, NULL), got = -12345.0;
    const char *end = s + strlen(s);
    const char *q = mb_parse_double(s, end, (locale_t)0, &got);
    if (q != end || memcmp(&want, &got, sizeof want))
        print_error("'%s': strtod %.17g, mb_parse_double %.17g (stopped %td early)\n", s, want, got, q ? end - q : -1);
    assert_ptr_equal(q, end);
    assert_memory_equal(&want, &got, sizeof want);
}

static void test_numbers_match_strtod(void **state)
{
    (void)state;
    static const char *const cases[] = {
        "0", "-0", "+0.0", ".5", "5.", "-.25", "1e5", "1E-5", "2.5e+3", "4000000.123456", "4000123.456789012",
        "0.1", "0.30000000000000004", "123456789012345678901234567890", "1e22", "1e23", "9007199254740993",
        "9007199254740992", "0.000000000000000000000000001", "1.7976931348623157e308", "4.9e-324", "1e-400",
        "00000000000000000000000000001.5", "3.14159265358979323846264338327950288",
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i)
        expect_parsed_like_strtod(cases[i]);
    /* Many values in every written form a mesh exporter uses, at magnitudes 1e-8 .. 1e8. */
    uint64_t h = 0x9E3779B97F4A7C15ull;
    char buf[64];
    for (int i = 0; i < 20000; ++i) {
        h ^= h << 13;
        h ^= h >> 7;
        h ^= h << 17;
        double x = ldexp((double)(h >> 11), -53) * pow(10.0, (int)(h % 17) - 8) * ((h >> 5) & 1 ? -1 : 1);
        static const char *const forms[] = {"%.17g", "%.6f", "%.9g", "%.7e", "%.4f", "%.15g"};
        snprintf(buf, sizeof buf, forms[i % 6], x);
        expect_parsed_like_strtod(buf);
    }
    double v;
    const char *junk[] = {"nan", "inf", "-", "+", ".", "e5", "0x10"};
    for (size_t i = 0; i < sizeof junk / sizeof junk[0]; ++i) {
        const char *q = mb_parse_double(junk[i], junk[i] + strlen(junk[i]), (locale_t)0, &v);
        assert_true(q == NULL || q < junk[i] + strlen(junk[i])); /* never a whole number */
    }
}

/* Georeferenced survey coordinates (4e6 offsets) read exactly in double: the same bits as
 * strtod, where a float would be 0.25 m off. */
static void test_obj_georeferenced_exact(void **state)
{
    (void)state;
    const char *coords[9] = {"4000000.123456", "5000000.654321", "123.000001", "4000001.987654", "5000000.000001",
                             "123.5", "4000000.5", "5000001.123456789", "-17.03125"};
    char obj[512];
    snprintf(obj, sizeof obj, "v %s %s %s\nv %s %s %s\nv %s %s %s\nf 1 2 3\n", coords[0], coords[1], coords[2],
             coords[3], coords[4], coords[5], coords[6], coords[7], coords[8]);
    mb_mesh m;
    load_ok(text("geo.obj", obj), &m);
    for (int i = 0; i < 9; ++i) {
        double want = strtod(coords[i], NULL);
        assert_memory_equal(&m.positions[i], &want, sizeof want);
    }
    assert_true(fabs(m.positions[0] - 4000000.123456) < 1e-9);
    assert_true(fabs((double)(float)4000000.123456 - 4000000.123456) > 0.1); /* what float would lose */
    mb_mesh_free(&m);
}

/* ------------------------------------------------------------------ OBJ threads */

/* A grid OBJ big enough to be cut in several parts, using every construct across the cuts:
 * relative and absolute indices, vt and vn, hard and smooth normals, quads, usemtl switches,
 * vertex lines interleaved with faces. */
static char *grid_obj(int n, size_t *size, int bad_face_at)
{
    size_t cap = (size_t)n * n * 200 + 4096, len = 0;
    char *s = malloc(cap);
    assert_non_null(s);
#define OUT(...) (len += (size_t)snprintf(s + len, cap - len, __VA_ARGS__))
    OUT("mtllib grid.mtl\n");
    int faces = 0;
    for (int j = 0; j <= n; ++j) {
        for (int i = 0; i <= n; ++i) {
            /* the later rows' vertices carry colours, so parts without colours get white */
            if (j > n / 2)
                OUT("v %.6f %.9f %.6f %.3f 0.5 1\n", i * 0.01, 4000000.0 + 0.001 * ((i * j) % 7), j * 0.01,
                    (double)i / n);
            else
                OUT("v %.6f %.9f %.6f\n", i * 0.01, 4000000.0 + 0.001 * ((i * j) % 7), j * 0.01);
            OUT("vt %.6f %.6f\nvn %.4f %.4f %.4f\n", (double)i / n, (double)j / n, 0.0, 1.0, (double)((i + j) % 3) * 0.1);
        }
        if (j == 0)
            continue;
        if (j % 5 == 0)
            OUT("usemtl m%d\n", j % 3);
        const int last = (j + 1) * (n + 1); /* vertices (and vt, vn) written so far */
        for (int i = 0; i < n; ++i) {
            int a = (j - 1) * (n + 1) + i + 1, b = a + 1, c = a + n + 1, d = c + 1;
            if (++faces == bad_face_at)
                OUT("f %d/%d/%d %d/%d/%d %d/%d/%d\n", a, a, a, b, b, 99999999, c, c, c);
            else if ((i + j) % 4 == 0) { /* relative to the last vertex written */
                int ra = a - last - 1, rb = b - last - 1, rc = c - last - 1, rd = d - last - 1;
                OUT("f %d/%d/%d %d/%d/%d %d/%d/%d %d/%d/%d\n", ra, ra, ra, rb, rb, rb, rd, rd, rd, rc, rc, rc);
            } else if ((i + j) % 4 == 1) /* a hard edge: one normal for the whole face */
                OUT("f %d/%d/%d %d/%d/%d %d/%d/%d\nf %d/%d %d/%d %d/%d\n", a, a, 1, b, b, 1, d, d, 1, a, a, d, d, c, c);
            else
                OUT("f %d/%d/%d %d/%d/%d %d/%d/%d %d/%d/%d\n", a, a, a, b, b, b, d, d, d, c, c, c);
        }
    }
#undef OUT
    *size = len;
    return s;
}

static void test_obj_same_for_any_thread_count(void **state)
{
    (void)state;
    text("grid.mtl", "newmtl m0\nKd 1 0 0\nnewmtl m1\nPm 0.5\nnewmtl m2\nPr 0.5\n");
    size_t size;
    char *s = grid_obj(120, &size, 0);
    assert_true(size > 4 * (64 << 10)); /* several parts of at least the minimum part size */
    const char *path = mb_test_write_file(mb_test_path("grid.obj"), s, size);
    free(s);
    mb_mesh one, two, three;
    load_threads(path, 1, &one);
    load_threads(path, 2, &two);
    load_threads(path, 3, &three);
    assert_int_equal(one.triangle_count, 120 * 120 * 2);
    assert_true(one.vertex_count > 121 * 121); /* the hard faces split vertices */
    assert_non_null(one.normals);
    assert_non_null(one.uvs);
    assert_int_equal(one.material_count, 4); /* default, then m2, m1, m0 in order of first use */
    assert_non_null(one.colors);
    assert_float_equal(one.colors[0], 1.0f, 0.0f); /* white where the file gave no colour */
    assert_float_equal(one.colors[4 * (121 * 120 + 120)], 1.0f, 0.0f);
    assert_float_equal(one.colors[4 * (121 * 120 + 60)], 0.5f, 0.0f);
    assert_float_equal(one.colors[4 * (121 * 120 + 60) + 1], 0.5f, 0.0f);
    expect_same_mesh(&one, &two);
    expect_same_mesh(&one, &three);
    mb_mesh_free(&one);
    mb_mesh_free(&two);
    mb_mesh_free(&three);

    /* The first bad face in file order is reported with the same line for any thread count. */
    s = grid_obj(120, &size, 120 * 100);
    path = mb_test_write_file(mb_test_path("grid_bad.obj"), s, size);
    free(s);
    char messages[2][1024];
    for (int t = 0; t < 2; ++t) {
        mb_mesh m;
        mb_error err = {{0}};
        mb_load_options o = {.threads = t + 1};
        assert_int_equal(mb_mesh_load(path, &o, &m, &err), MB_ERR_INPUT);
        snprintf(messages[t], sizeof messages[t], "%s", err.message);
    }
    assert_string_equal(messages[0], messages[1]);
    assert_non_null(strstr(messages[0], "normal (vn) 99999999"));
}

/* ------------------------------------------------------------------ PLY */

#define PLY_XYZ "property float x\nproperty float y\nproperty float z\n"
#define PLY_FACES(n) "element face " #n "\nproperty list uchar int vertex_indices\n"

static void test_ply_uv_names(void **state)
{
    (void)state;
    static const char *const names[][2] = {{"u", "v"}, {"s", "t"}, {"texture_u", "texture_v"}, {"texture_s", "texture_t"}};
    for (int n = 0; n < 4; ++n) {
        char ply[512], file[32];
        snprintf(ply, sizeof ply,
                 "ply\nformat ascii 1.0\nelement vertex 3\n" PLY_XYZ "property float %s\nproperty float %s\n"
                 PLY_FACES(1) "end_header\n0 0 0 0 0\n1 0 0 1 0.25\n0 1 0 0 1\n3 0 1 2\n",
                 names[n][0], names[n][1]);
        snprintf(file, sizeof file, "uv%d.ply", n);
        mb_mesh m;
        load_ok(text(file, ply), &m);
        assert_non_null(m.uvs);
        const float want[6] = {0, 1, 1, 0.75f, 0, 0};
        for (int i = 0; i < 6; ++i)
            assert_float_equal(m.uvs[i], want[i], 0.0f);
        mb_mesh_free(&m);
    }
}

/* MeshLab's wedge UVs: per-corner "texcoord" lists win over vertex UVs; a quad's corners are
 * split with its fan. */
static void test_ply_face_texcoords(void **state)
{
    (void)state;
    mb_mesh m;
    load_ok(text("wedge.ply", "ply\nformat ascii 1.0\nelement vertex 4\n" PLY_XYZ
                              "element face 2\nproperty list uchar int vertex_indices\n"
                              "property list uchar float texcoord\nend_header\n"
                              "0 0 0\n1 0 0\n1 1 0\n0 1 0\n"
                              "4 0 1 2 3 8 0.1 0.1 0.2 0.1 0.2 0.2 0.1 0.2\n"
                              "3 0 2 3 6 0.5 0.5 0.6 0.6 0.5 0.6\n"),
            &m);
    assert_int_equal(m.triangle_count, 3);
    assert_int_equal(m.polygons_split, 1);
    const float want[3][6] = {{0.1f, 0.1f, 0.2f, 0.1f, 0.2f, 0.2f}, {0.1f, 0.1f, 0.2f, 0.2f, 0.1f, 0.2f},
                              {0.5f, 0.5f, 0.6f, 0.6f, 0.5f, 0.6f}};
    for (int t = 0; t < 3; ++t)
        for (int j = 0; j < 3; ++j) {
            assert_float_equal(m.uvs[6 * t + 2 * j], want[t][2 * j], 0.0f);
            assert_float_equal(m.uvs[6 * t + 2 * j + 1], 1.0f - want[t][2 * j + 1], 0.0f);
        }
    mb_mesh_free(&m);
    expect_error(text("wedge_bad.ply", "ply\nformat ascii 1.0\nelement vertex 3\n" PLY_XYZ
                                       "element face 1\nproperty list uchar int vertex_indices\n"
                                       "property list uchar float texcoord\nend_header\n"
                                       "0 0 0\n1 0 0\n0 1 0\n3 0 1 2 4 0 0 1 1\n"),
                 "4 texcoord values for 3 corners", NULL);
}

/* Stanford's igea stores strips: -1 restarts, every other triangle reversed. */
static void test_ply_tristrips(void **state)
{
    (void)state;
    mb_mesh m;
    const char *p = text("strips.ply", "ply\nformat ascii 1.0\nelement vertex 6\n" PLY_XYZ
                                       "element tristrips 1\nproperty list int int vertex_indices\nend_header\n"
                                       "0 0 0\n0 1 0\n1 0 0\n1 1 0\n2 0 0\n2 1 0\n"
                                       "9 0 1 2 3 -1 2 3 4 5\n");
    load_ok(p, &m);
    const uint32_t want[4][3] = {{0, 1, 2}, {2, 1, 3}, {2, 3, 4}, {4, 3, 5}};
    assert_int_equal(m.triangle_count, 4);
    for (int t = 0; t < 4; ++t)
        for (int j = 0; j < 3; ++j)
            assert_int_equal(m.indices[3 * t + j], want[t][j]);
    /* consistent winding: every triangle faces the same way (-z) */
    for (size_t t = 0; t < m.triangle_count; ++t) {
        const double *a = vpos(&m, t, 0), *b = vpos(&m, t, 1), *c = vpos(&m, t, 2);
        double z = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
        assert_true(z < 0);
    }
    mb_mesh_free(&m);
    /* stitching triangles with a repeated vertex are dropped */
    load_ok(text("strips2.ply", "ply\nformat ascii 1.0\nelement vertex 4\n" PLY_XYZ
                                "element tristrips 1\nproperty list int int vertex_indices\nend_header\n"
                                "0 0 0\n0 1 0\n1 0 0\n1 1 0\n6 0 1 2 2 3 3\n"),
            &m);
    assert_int_equal(m.triangle_count, 1);
    mb_mesh_free(&m);
    expect_error(text("strips_bad.ply", "ply\nformat ascii 1.0\nelement vertex 3\n" PLY_XYZ
                                        "element tristrips 1\nproperty list int int vertex_indices\nend_header\n"
                                        "0 0 0\n0 1 0\n1 0 0\n4 0 1 2 3\n"),
                 "strip 0 uses vertex index 3, out of range", NULL);
}

static void test_ply_colors(void **state)
{
    (void)state;
    mb_mesh m;
    load_ok(text("rgb.ply", "ply\nformat ascii 1.0\nelement vertex 3\n" PLY_XYZ
                            "property uchar red\nproperty uchar green\nproperty uchar blue\n" PLY_FACES(1)
                            "end_header\n0 0 0 255 0 51\n1 0 0 0 255 0\n0 1 0 0 0 255\n3 0 1 2\n"),
            &m);
    assert_float_equal(m.colors[0], 1.0f, 0.0f);
    assert_float_equal(m.colors[2], 0.2f, 1e-7f);
    assert_float_equal(m.colors[3], 1.0f, 0.0f); /* no alpha: opaque */
    mb_mesh_free(&m);
    load_ok(text("rgbaf.ply", "ply\nformat ascii 1.0\nelement vertex 3\n" PLY_XYZ
                              "property float diffuse_red\nproperty float diffuse_green\nproperty float diffuse_blue\n"
                              "property float alpha\nproperty ushort quality\n" PLY_FACES(1)
                              "end_header\n0 0 0 0.25 0.5 2 0.5 7\n1 0 0 0 0 0 1 7\n0 1 0 1 1 1 0 7\n3 0 1 2\n"),
            &m);
    const float want[4] = {0.25f, 0.5f, 1.0f, 0.5f}; /* floats as they are, clamped */
    for (int k = 0; k < 4; ++k)
        assert_float_equal(m.colors[k], want[k], 0.0f);
    assert_float_equal(m.colors[4 * 2 + 3], 0.0f, 0.0f);
    mb_mesh_free(&m);
}

/* One mesh written as ascii, little- and big-endian PLY, with properties in an odd order and of
 * odd types, and elements the reader does not know (with lists) before and between: all three
 * load to the same bits. */
static size_t put(unsigned char *b, size_t n, const void *v, size_t size, int big)
{
    for (size_t i = 0; i < size; ++i)
        b[n + i] = ((const unsigned char *)v)[big ? size - 1 - i : i];
    return n + size;
}

static const char *odd_header(const char *format)
{
    static char h[1024];
    snprintf(h, sizeof h,
             "ply\nformat %s 1.0\ncomment made by mesh_readers.c\nobj_info odd layout\n"
             "element material 1\nproperty list uchar float values\nproperty uchar id\n"
             "element face 2\nproperty uchar flags\nproperty list ushort uint vertex_indices\n"
             "element vertex 4\nproperty double z\nproperty short nx_not_a_normal\nproperty double y\n"
             "property uchar x\nproperty list uchar int extra\n"
             "element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n",
             format);
    return h;
}

static size_t odd_binary(unsigned char *b, int big)
{
    size_t n = strlen(odd_header(big ? "binary_big_endian" : "binary_little_endian"));
    memcpy(b, odd_header(big ? "binary_big_endian" : "binary_little_endian"), n);
    unsigned char u8 = 2;
    float fl[2] = {0.5f, -1.0f};
    n = put(b, n, &u8, 1, big);
    n = put(b, n, &fl[0], 4, big);
    n = put(b, n, &fl[1], 4, big);
    u8 = 9;
    n = put(b, n, &u8, 1, big);
    const uint32_t faces[2][4] = {{0, 1, 2, 3}, {0, 2, 1, 0}};
    const uint16_t corners[2] = {4, 3};
    for (int f = 0; f < 2; ++f) {
        u8 = 7;
        n = put(b, n, &u8, 1, big);
        n = put(b, n, &corners[f], 2, big);
        for (int k = 0; k < corners[f]; ++k)
            n = put(b, n, &faces[f][k], 4, big);
    }
    const double zy[4][2] = {{4000000.25, 0}, {4000000.5, 0}, {4000000.75, 1}, {4000001.0, 1}};
    const uint8_t x[4] = {0, 1, 1, 0};
    for (int v = 0; v < 4; ++v) {
        int16_t s = -3;
        n = put(b, n, &zy[v][0], 8, big);
        n = put(b, n, &s, 2, big);
        n = put(b, n, &zy[v][1], 8, big);
        n = put(b, n, &x[v], 1, big);
        u8 = (uint8_t)v;
        n = put(b, n, &u8, 1, big);
        for (int k = 0; k < v; ++k) {
            int32_t e = k;
            n = put(b, n, &e, 4, big);
        }
    }
    int32_t e[2] = {0, 1};
    n = put(b, n, &e[0], 4, big);
    n = put(b, n, &e[1], 4, big);
    return n;
}

static void test_ply_layouts_and_endianness(void **state)
{
    (void)state;
    char ascii[2048];
    snprintf(ascii, sizeof ascii,
             "%s2 0.5 -1 9\n7 4 0 1 2 3\n7 3 0 2 1\n"
             "4000000.25 -3 0 0 0\n4000000.5 -3 0 1 1 0\n4000000.75 -3 1 1 2 0 1\n4000001 -3 1 0 3 0 1 2\n0 1\n",
             odd_header("ascii"));
    unsigned char le[2048], be[2048];
    size_t nle = odd_binary(le, 0), nbe = odd_binary(be, 1);
    mb_mesh a, b, c;
    load_ok(text("odd_ascii.ply", ascii), &a);
    load_ok(mb_test_write_file(mb_test_path("odd_le.ply"), le, nle), &b);
    load_ok(mb_test_write_file(mb_test_path("odd_be.ply"), be, nbe), &c);
    assert_int_equal(a.vertex_count, 4);
    assert_int_equal(a.triangle_count, 3);
    assert_int_equal(a.polygons_split, 1);
    assert_null(a.normals); /* nx_not_a_normal is not a normal */
    assert_float_equal(a.positions[3 * 2 + 0], 1.0, 0.0);
    assert_float_equal(a.positions[3 * 2 + 2], 4000000.75, 0.0); /* double z, exact */
    expect_same_mesh(&a, &b);
    expect_same_mesh(&a, &c);
    mb_mesh_free(&a);
    mb_mesh_free(&b);
    mb_mesh_free(&c);

    /* cut anywhere in the body: truncated, never a crash or a partial mesh */
    for (size_t cut = strlen(odd_header("binary_big_endian")); cut < nbe; cut += 3)
        expect_error(mb_test_write_file(mb_test_path("odd_cut.ply"), be, cut), "truncated", NULL);
}

static void test_ply_header_counts(void **state)
{
    (void)state;
    /* 2^32 faces announced in a small binary file: refused before any allocation */
    unsigned char buf[512];
    const char *h = "ply\nformat binary_little_endian 1.0\nelement vertex 3\n" PLY_XYZ
                    "element face 4294967296\nproperty list uchar int vertex_indices\nend_header\n";
    size_t n = strlen(h);
    memcpy(buf, h, n);
    memset(buf + n, 0, 36 + 13);
    expect_error(mb_test_write_file(mb_test_path("faces32.ply"), buf, n + 36 + 13), "truncated", NULL);
    expect_error(text("vneg.ply", "ply\nformat ascii 1.0\nelement vertex -1\nend_header\n"), "element", NULL);
    /* records without properties take no bytes: skipped at once, however many */
    expect_error(text("nothing.ply", "ply\nformat ascii 1.0\nelement nothing 4611686018427387904\nelement vertex 3\n"
                                     PLY_XYZ "end_header\n0 0 0\n1 0 0\n0 1 0\n"),
                 "no triangles", NULL);
    expect_error(text("noxyz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n"),
                 "x, y and z", NULL);
    expect_error(text("twice.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float x\n"
                                   "end_header\n"),
                 "twice", NULL);
    const char *p = text("ascii_bad.ply", "ply\nformat ascii 1.0\nelement vertex 3\n" PLY_XYZ PLY_FACES(1)
                                          "end_header\n0 0 0\n1 0 0\n0 1 zero\n3 0 1 2\n");
    expect_error(p, at_line(p, 12), "not a number");
}

/* ------------------------------------------------------------------ OFF */

static void test_off_variants(void **state)
{
    (void)state;
    mb_mesh m;
    load_ok(text("comments.off", "# written by hand\n\n# another comment\nOFF\n\n# counts next\n4 2 0\n"
                                 "0 0 0 # a vertex\n1 0 0\n\n1 1 0\n0 1 0\n3 0 1 2\n# between faces\n3 0 2 3\n"),
            &m);
    assert_int_equal(m.vertex_count, 4);
    assert_int_equal(m.triangle_count, 2);
    mb_mesh_free(&m);

    load_ok(text("counts.off", "OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"), &m);
    assert_int_equal(m.triangle_count, 1);
    mb_mesh_free(&m);
    load_ok(text("glued.off", "OFF3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"), &m);
    assert_int_equal(m.triangle_count, 1);
    mb_mesh_free(&m);

    /* COFF: integer colours are 0..255, float ones 0..1, alpha optional; face colours skipped */
    load_ok(text("c.off", "COFF\n3 1 0\n0 0 0 255 0 51\n1 0 0 0.5 0.25 1 0.5\n0 1 0 0 0 255 255\n3 0 1 2 9 9 9\n"), &m);
    assert_non_null(m.colors);
    const float want[3][4] = {{1, 0, 0.2f, 1}, {0.5f, 0.25f, 1, 0.5f}, {0, 0, 1, 1}};
    for (int v = 0; v < 3; ++v)
        for (int k = 0; k < 4; ++k)
            assert_float_equal(m.colors[4 * v + k], want[v][k], 1e-7f);
    mb_mesh_free(&m);

    load_ok(text("n.off", "NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n"), &m);
    assert_non_null(m.normals);
    assert_float_equal(m.normals[5], 1.0f, 0.0f);
    mb_mesh_free(&m);

    load_ok(text("st.off", "STOFF\n3 1 0\n0 0 0 0 0\n1 0 0 1 0.25\n0 1 0 0 1\n3 0 1 2\n"), &m);
    assert_non_null(m.uvs);
    assert_float_equal(m.uvs[3], 0.75f, 0.0f);
    mb_mesh_free(&m);

    load_ok(text("cn.off", "CNOFF\n3 1 0\n0 0 0 0 0 1 255 255 255\n1 0 0 0 0 1 0 0 0\n0 1 0 0 0 1 1.0 0.0 0.0\n3 0 1 2\n"),
            &m);
    assert_non_null(m.normals);
    assert_non_null(m.colors);
    assert_float_equal(m.colors[4 * 2], 1.0f, 0.0f);
    assert_float_equal(m.colors[4 * 1], 0.0f, 0.0f);
    mb_mesh_free(&m);

    load_ok(text("stcn.off", "STCNOFF\n3 1 0\n0 0 0 0 0 1 1 1 1 0 0\n1 0 0 0 0 1 1 1 1 1 0\n0 1 0 0 0 1 1 1 1 0 1\n"
                             "3 0 1 2\n"),
            &m);
    assert_non_null(m.uvs);
    assert_non_null(m.colors);
    mb_mesh_free(&m);

    expect_error(text("4.off", "4OFF\n1 0 0\n0 0 0 0\n"), "not supported", NULL);
    expect_error(text("bin.off", "OFF BINARY\n"), "binary OFF", NULL);
    const char *p = text("fewer.off", "OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n# padding\n");
    expect_error(p, at_line(p, 4), "too few");
    expect_error(text("faces32.off", "OFF\n3 4294967296 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"), "truncated", NULL);
}

/* ------------------------------------------------------------------ files that are no meshes */

static void test_not_regular_files(void **state)
{
    (void)state;
    const char *fifo = mb_test_path("pipe.obj");
    unlink(fifo);
    assert_int_equal(mkfifo(fifo, 0600), 0);
    expect_error(fifo, "is a FIFO", NULL); /* and it returns instead of waiting for a writer */
    unlink(fifo);
    static const char *const empty[] = {"e.obj", "e.ply", "e.off", "e.stl"};
    for (int i = 0; i < 4; ++i)
        expect_error(text(empty[i], ""), "empty", NULL);
    expect_error(text("blank.obj", "\n\n  \n# nothing\n"), "no triangles", NULL);
}

/* A binary STL whose 80-byte header starts with "solid" (as some exporters write) is binary. */
static void test_stl_binary_named_solid(void **state)
{
    (void)state;
    unsigned char b[84 + 50];
    memset(b, 0, sizeof b);
    memcpy(b, "solid but binary", 16);
    b[80] = 1;
    const float tri[12] = {0, 0, 1, 0, 0, 4000000.5f, 1, 0, 4000000.5f, 0, 1, 4000000.5f};
    memcpy(b + 84, tri, sizeof tri);
    mb_mesh m;
    load_ok(mb_test_write_file(mb_test_path("solid.stl"), b, sizeof b), &m);
    assert_int_equal(m.triangle_count, 1);
    assert_int_equal(m.vertex_count, 3);
    assert_float_equal(m.positions[2], 4000000.5, 0.0);
    mb_mesh_free(&m);
    const char *p = text("four.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                                     "vertex 0 1 0\nvertex 1 1 0\nendloop\nendfacet\nendsolid x\n");
    expect_error(p, at_line(p, 7), "fourth vertex");
    expect_error(text("open.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"), "truncated", NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_obj_hard_edges_split_vertices),
        cmocka_unit_test(test_obj_flat_shading),
        cmocka_unit_test(test_obj_smooth_normals_keep_vertices),
        cmocka_unit_test(test_obj_vertex_colors_and_w),
        cmocka_unit_test(test_obj_materials),
        cmocka_unit_test(test_obj_relative_indices),
        cmocka_unit_test(test_obj_missing_references),
        cmocka_unit_test(test_numbers_match_strtod),
        cmocka_unit_test(test_obj_georeferenced_exact),
        cmocka_unit_test(test_obj_same_for_any_thread_count),
        cmocka_unit_test(test_ply_uv_names),
        cmocka_unit_test(test_ply_face_texcoords),
        cmocka_unit_test(test_ply_tristrips),
        cmocka_unit_test(test_ply_colors),
        cmocka_unit_test(test_ply_layouts_and_endianness),
        cmocka_unit_test(test_ply_header_counts),
        cmocka_unit_test(test_off_variants),
        cmocka_unit_test(test_not_regular_files),
        cmocka_unit_test(test_stl_binary_named_solid),
    };
    return cmocka_run_group_tests(tests, setup, mb_test_scratch_teardown);
}
