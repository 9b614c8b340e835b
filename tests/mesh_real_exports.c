/* mesh_real_exports.c - OBJ files as real tools write them (mesh/load_obj.c, mesh/reader.c):
 * ZBrush polypaint (#MRGB) read as vertex colour with the mask as alpha, a UTF-8 byte-order
 * mark skipped, UTF-16 text named in the error instead of "no triangles". */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "maskbake.h"
#include "tests/test_util.h"

/* Four vertices, two triangles; ZBrush writes its polypaint after the vertices, 64 a line. */
static const char kQuad[] = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

static void test_mrgb_polypaint(void **state)
{
    (void)state;
    /* Two #MRGB lines (3 entries, then 1), as the line-splitting of a longer block gives. */
    char text[512];
    snprintf(text, sizeof text, "%s#MRGB ff0080ff00ff000040123456\n#MRGB 80FFFFFF\nf 1 2 3\nf 1 3 4\n", kQuad);
    const char *path = mb_test_write_text(mb_test_path("painted.obj"), text);
    mb_mesh m;
    mb_error err = {{0}};
    mb_test_check(mb_mesh_load(path, NULL, &m, &err), &err);
    assert_non_null(m.colors);
    const float want[4][4] = {{0, 128 / 255.0f, 1, 1}, {1, 0, 0, 0}, {0x12 / 255.0f, 0x34 / 255.0f, 0x56 / 255.0f, 0x40 / 255.0f},
                              {1, 1, 1, 128 / 255.0f}};
    for (int v = 0; v < 4; ++v)
        for (int c = 0; c < 4; ++c)
            assert_true(fabsf(m.colors[4 * v + c] - want[v][c]) < 1e-6f);
    mb_mesh_free(&m);

    /* More entries than vertices, and a malformed entry, are errors naming the file. */
    snprintf(text, sizeof text, "%s#MRGB ff000000ff000000ff000000ff000000ff000000\nf 1 2 3\n", kQuad);
    path = mb_test_write_text(mb_test_path("too_many.obj"), text);
    assert_int_equal(mb_mesh_load(path, NULL, &m, &err), MB_ERR_INPUT);
    assert_non_null(strstr(err.message, "5 ZBrush polypaint (#MRGB) entries for 4 vertices"));
    snprintf(text, sizeof text, "%s#MRGB ff00zz00\nf 1 2 3\n", kQuad);
    path = mb_test_write_text(mb_test_path("bad_hex.obj"), text);
    assert_int_equal(mb_mesh_load(path, NULL, &m, &err), MB_ERR_INPUT);
    assert_non_null(strstr(err.message, "bad_hex.obj"));
    assert_non_null(strstr(err.message, "not 8 hex digits"));
}

static void test_text_encodings(void **state)
{
    (void)state;
    char text[256];
    snprintf(text, sizeof text, "\xEF\xBB\xBFv 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n");
    const char *path = mb_test_write_text(mb_test_path("bom.obj"), text);
    mb_mesh m;
    mb_error err = {{0}};
    mb_test_check(mb_mesh_load(path, NULL, &m, &err), &err);
    assert_int_equal(m.vertex_count, 3);
    assert_int_equal(m.triangle_count, 1);
    mb_mesh_free(&m);

    /* The same text as UTF-16 (little-endian with a mark, big-endian without one). */
    const char *plain = "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n";
    const size_t n = strlen(plain);
    unsigned char *le = malloc(2 * n + 2), *be = malloc(2 * n);
    assert_non_null(le);
    assert_non_null(be);
    le[0] = 0xFF, le[1] = 0xFE;
    for (size_t i = 0; i < n; ++i) {
        le[2 + 2 * i] = (unsigned char)plain[i], le[3 + 2 * i] = 0;
        be[2 * i] = 0, be[2 * i + 1] = (unsigned char)plain[i];
    }
    path = mb_test_write_file(mb_test_path("utf16le.obj"), le, 2 * n + 2);
    assert_int_equal(mb_mesh_load(path, NULL, &m, &err), MB_ERR_INPUT);
    assert_non_null(strstr(err.message, "utf16le.obj: is UTF-16 text"));
    path = mb_test_write_file(mb_test_path("utf16be.obj"), be, 2 * n);
    assert_int_equal(mb_mesh_load(path, NULL, &m, &err), MB_ERR_INPUT);
    assert_non_null(strstr(err.message, "utf16be.obj: is UTF-16 or UTF-32"));
    free(le);
    free(be);
}

static int setup(void **state)
{
    (void)state;
    return mb_test_scratch_dir("mesh_real_exports") ? 0 : -1;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mrgb_polypaint),
        cmocka_unit_test(test_text_encodings),
    };
    return cmocka_run_group_tests(tests, setup, mb_test_scratch_teardown);
}
