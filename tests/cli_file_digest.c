/* cli_file_digest.c - the run's record of file hashes (core/file_digest.h) and the output guard
 * that fills it: a file the guard read whole is recorded with the XXH3-64 of its bytes, the
 * stamp's hash then comes from the record (a planted hash proves it) until the file changes;
 * the guard's needle search finds an mtllib after a megabyte of near misses. */
#define _XOPEN_SOURCE 700
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "core/file_digest.h"
#include "maskbake/output.h"
#include "test_util.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static int setup(void **state)
{
    (void)state;
    return mb_test_scratch_dir("cli_file_digest") ? 0 : -1;
}

/* Writes an OBJ of a megabyte and more: comment lines of near misses ("mtlli", "mtl", lone
 * m's, so the search's first byte matches all the time), then "mtllib <mtl>" and a triangle.
 * Returns its bytes' XXH3-64. */
static uint64_t write_decoy_obj(const char *path, const char *mtl)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    XXH3_state_t *h = XXH3_createState();
    XXH3_64bits_reset(h);
    char line[128];
    for (int i = 0; i < 30000; ++i) {
        int n = snprintf(line, sizeof line, "# mtlli m mtl mm mtllix %d mmmmmmm\n", i);
        fwrite(line, 1, (size_t)n, f);
        XXH3_64bits_update(h, line, (size_t)n);
    }
    int n = snprintf(line, sizeof line, "mtllib %s\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", mtl);
    fwrite(line, 1, (size_t)n, f);
    XXH3_64bits_update(h, line, (size_t)n);
    fclose(f);
    uint64_t hash = XXH3_64bits_digest(h);
    XXH3_freeState(h);
    return hash;
}

static void test_hash_is_the_files_xxh3(void **state)
{
    (void)state;
    char obj[1024];
    snprintf(obj, sizeof obj, "%s", mb_test_path("plain.obj"));
    const uint64_t expected = write_decoy_obj(obj, "plain.mtl");
    uint64_t hash = 0;
    mb_error err = {{0}};
    mb_test_check(mb_file_hash(obj, NULL, &hash, &err), &err);
    assert_int_equal(hash, expected);
    /* A folder (a part folder of meshes) hashes its entries' names: another name changes it. */
    char dir[1024];
    snprintf(dir, sizeof dir, "%s", mb_test_path("folder"));
    assert_int_equal(mkdir(dir, 0777), 0);
    mb_test_write_text(mb_test_path("folder/a.obj"), "v 0 0 0\n");
    uint64_t before = 0, again = 0, after = 0;
    mb_test_check(mb_file_hash(dir, NULL, &before, &err), &err);
    mb_test_check(mb_file_hash(dir, NULL, &again, &err), &err);
    mb_test_write_text(mb_test_path("folder/b.obj"), "v 0 0 0\n");
    mb_test_check(mb_file_hash(dir, NULL, &after, &err), &err);
    assert_true(before == again && before != after);
    /* Neither a regular file nor a folder: refused by name, unopened. */
    char fifo[1024];
    snprintf(fifo, sizeof fifo, "%s", mb_test_path("pipe"));
    assert_int_equal(mkfifo(fifo, 0600), 0);
    assert_int_equal(mb_file_hash(fifo, NULL, &hash, &err), MB_ERR_INPUT);
    assert_non_null(strstr(err.message, "not a regular file"));
}

static void test_guard_records_what_it_read_whole(void **state)
{
    (void)state;
    char obj[1024], ply[1024], out[1024];
    snprintf(obj, sizeof obj, "%s", mb_test_path("decoys.obj"));
    snprintf(ply, sizeof ply, "%s", mb_test_path("head.ply"));
    snprintf(out, sizeof out, "%s", mb_test_path("ao.png"));
    const uint64_t expected = write_decoy_obj(obj, "looks.mtl");
    FILE *f = fopen(ply, "wb");
    assert_non_null(f);
    fputs("ply\nformat ascii 1.0\nelement vertex 0\nend_header\n", f);
    fclose(f);
    mb_file_digests digests = {0};
    mb_error err = {{0}};
    const char *inputs[2] = {obj, ply};
    const char *outputs[1] = {out};
    mb_test_check(mb_output_guard_check(inputs, 2, outputs, 1, 0, NULL, &digests, &err), &err);
    /* Both were hashed whole on the way (the PLY read on past the header its scan needs), so
     * the identity reads neither again. */
    assert_int_equal(digests.count, 2);
    assert_int_equal(digests.items[0].hash, expected);
    uint64_t hash = 0;
    mb_test_check(mb_file_hash(obj, &digests, &hash, &err), &err);
    assert_int_equal(hash, expected);

    /* The record answers while the file is unchanged: a planted hash comes back. */
    digests.items[0].hash = expected ^ 1;
    mb_test_check(mb_file_hash(obj, &digests, &hash, &err), &err);
    assert_int_equal(hash, expected ^ 1);
    /* Changed (one more byte), it is read again. */
    f = fopen(obj, "ab");
    assert_non_null(f);
    fputc('\n', f);
    fclose(f);
    mb_test_check(mb_file_hash(obj, &digests, &hash, &err), &err);
    assert_int_not_equal(hash, expected ^ 1);
    assert_int_not_equal(hash, expected);
    uint64_t fresh = 0;
    mb_test_check(mb_file_hash(obj, NULL, &fresh, &err), &err);
    assert_int_equal(hash, fresh);
    mb_file_digests_free(&digests);
    assert_int_equal(digests.count, 0);
}

static void test_mtllib_after_near_misses_is_found(void **state)
{
    (void)state;
    char obj[1024], out[1024];
    snprintf(obj, sizeof obj, "%s", mb_test_path("named.obj"));
    snprintf(out, sizeof out, "%s", mb_test_path("report.json"));
    write_decoy_obj(obj, "report.json");
    mb_error err = {{0}};
    const char *inputs[1] = {obj};
    const char *outputs[1] = {out};
    assert_int_equal(mb_output_guard_check(inputs, 1, outputs, 1, 1, NULL, NULL, &err), MB_ERR_USAGE);
    assert_non_null(strstr(err.message, "report.json"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hash_is_the_files_xxh3),
        cmocka_unit_test(test_guard_records_what_it_read_whole),
        cmocka_unit_test(test_mtllib_after_near_misses_is_found),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
