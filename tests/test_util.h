/* test_util.h - scaffolding shared by the cmocka unit tests: one scratch directory per test
 * binary and whole-file helpers. Every helper asserts (fails the running test) instead of
 * returning an error, except where the test itself needs to see the failure. */
#ifndef MB_TEST_UTIL_H
#define MB_TEST_UTIL_H

#include <stddef.h>

#include "maskbake.h"

/* Creates "$MB_TEST_TMP/<name>-<pid>" ($MB_TEST_TMP defaults to /tmp when unset or empty) and
 * makes it the directory mb_test_path names into. Returns its path (static storage), or NULL
 * when it cannot be created (so a cmocka group setup can return -1). */
const char *mb_test_scratch_dir(const char *name);

/* The current scratch directory (as mb_test_scratch_dir returned it; "" before that). */
const char *mb_test_scratch(void);

/* "<scratch>/<name>" in one of 8 rotating static buffers: valid until 8 more calls. */
const char *mb_test_path(const char *name);

/* Writes size bytes of data to path (created or truncated), asserting success; returns path
 * so callers can name and write in one expression. */
const char *mb_test_write_file(const char *path, const void *data, size_t size);

/* mb_test_write_file of a NUL-terminated text (without its terminator). */
const char *mb_test_write_text(const char *path, const char *text);

/* Reads the whole file, asserting success. The caller frees the result, which is followed by
 * a NUL byte (so text can be used as a string); *size (when size is not NULL) gets its length. */
unsigned char *mb_test_read_file(const char *path, size_t *size);

/* Number of entries of dir whose name contains ".tmp-" (mb_temp_create's marker) or starts
 * with ".maskbake-" (mb_private_dir_create's): what an
 * interrupted or failed write would leave behind. Asserts that dir can be opened. */
int mb_test_temp_files(const char *dir);

/* Removes dir and everything below it, without following symbolic links. Returns 0 on
 * success; a missing dir is not an error. */
int mb_test_remove_tree(const char *dir);

/* cmocka group teardown: removes the scratch directory. Always returns 0, so a test that
 * already failed is reported as such rather than as a teardown failure. */
int mb_test_scratch_teardown(void **state);

/* Fails the running test with err's message unless result is MB_OK. */
void mb_test_check(mb_result result, const mb_error *err);

/* Options for small test bakes: size x size texels, `samples` AO rays, no padding, 2 threads,
 * seed 7, defaults elsewhere. */
mb_bake_options mb_test_bake_options(int size, int samples);

/* The unit square [0, 1]^2 at height z as two triangles, UVs (x, y) (glTF's v down: texel row j
 * of a bake is y in [j/H, (j+1)/H)), normal +z: a flat low poly. Asserts. */
void mb_test_unit_square(mb_mesh *m, double z);

/* Asserts that every plane a baked is baked in b with the same bits (width * height floats). */
void mb_test_same_planes(const mb_bake_result *a, const mb_bake_result *b);

#endif
