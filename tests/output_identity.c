/* output_identity.c - the bake's identity (maskbake/output.h) and the reference lists it reads
 * (mesh/references.h): a glTF's .bin and images, an OBJ's .mtl and its maps, a PLY's texture are
 * its files; one changed byte in any of them, a referenced file appearing, other settings or
 * another build change the identity, and the difference names the file; a file the run's record
 * holds (its hash and the names it references) is not read again. */
#define _XOPEN_SOURCE 700
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "mesh/references.h"
#include "maskbake/output.h"
#include "test_util.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static int setup(void **state)
{
    (void)state;
    return mb_test_scratch_dir("output_identity") ? 0 : -1;
}

static char *path_of(const char *name)
{
    char *p = strdup(mb_test_path(name));
    assert_non_null(p);
    return p;
}

/* The identity of low (OBJ) over high (glTF) with settings, built once per test. */
static void identify(const char *low, const char *high, const char *settings, uint64_t build,
                     mb_file_digests *digests, mb_identity *id)
{
    mb_identity_options o = {.low = low, .high = high, .settings = settings, .build = build, .digests = digests};
    mb_error err = {{0}};
    mb_test_check(mb_identity_compute(&o, id, &err), &err);
}

static void test_files_references_and_differences(void **state)
{
    (void)state;
    char *obj = path_of("low.obj"), *mtl = path_of("low.mtl"), *map = path_of("kd.png");
    char *gltf = path_of("high.gltf"), *bin = path_of("high.bin"), *img = path_of("high.png");
    char *absent = path_of("later.png");
    mb_test_write_text(obj, "mtllib low.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n");
    mb_test_write_text(mtl, "newmtl m\nPm 0.5\nmap_Kd -s 1 1 1 kd.png\nmap_Ks later.png\n");
    mb_test_write_text(map, "kd");
    mb_test_write_text(gltf, "{\"asset\": {\"version\": \"2.0\"}, \"buffers\": [{\"uri\": \"high.bin\", \"byteLength\": 4}],"
                             " \"images\": [{\"uri\": \"high.png\"}, {\"uri\": \"data:image/png;base64,AAAA\"}]}");
    mb_test_write_text(bin, "bin!");
    mb_test_write_text(img, "png");
    unlink(absent);

    mb_identity a, b;
    identify(obj, gltf, "--size 64", 1, NULL, &a);
    /* low.obj, low.mtl, kd.png, later.png (absent), high.gltf, high.bin, high.png */
    assert_int_equal(a.file_count, 7);
    assert_string_equal(a.files[0].path, obj);
    assert_int_equal(a.files[0].referenced, 0);
    assert_int_equal(a.files[1].role, MB_IDENTITY_LOW);
    assert_int_equal(a.files[1].referenced, 1);
    assert_non_null(strstr(a.files[2].path, "kd.png"));
    assert_int_equal(a.files[3].present, 0);
    assert_int_equal(a.files[4].role, MB_IDENTITY_HIGH);
    assert_non_null(strstr(a.files[5].path, "high.bin"));
    assert_non_null(strstr(a.files[6].path, "high.png"));
    assert_int_equal(mb_identity_combine(&a), a.hash);

    /* The same inputs: the same identity, no difference. */
    identify(obj, gltf, "--size 64", 1, NULL, &b);
    assert_int_equal(a.hash, b.hash);
    assert_int_equal(mb_identity_difference(&a, &b, NULL, 0), 0);
    mb_identity_free(&b);

    /* One byte of the .bin: another identity, and the difference names high.bin. */
    mb_test_write_text(bin, "bin?");
    identify(obj, gltf, "--size 64", 1, NULL, &b);
    assert_int_not_equal(a.hash, b.hash);
    char why[1024];
    assert_int_equal(mb_identity_difference(&a, &b, why, sizeof why), 1);
    assert_non_null(strstr(why, "high.bin"));
    assert_non_null(strstr(why, "which the high poly references"));
    mb_identity_free(&b);
    mb_test_write_text(bin, "bin!");

    /* A referenced file that appears is a change too. */
    mb_test_write_text(absent, "now here");
    identify(obj, gltf, "--size 64", 1, NULL, &b);
    assert_int_equal(mb_identity_difference(&a, &b, why, sizeof why), 1);
    assert_non_null(strstr(why, "later.png"));
    mb_identity_free(&b);
    unlink(absent);

    /* Other settings, another build. */
    identify(obj, gltf, "--size 128", 1, NULL, &b);
    assert_int_equal(mb_identity_difference(&a, &b, why, sizeof why), 1);
    assert_string_equal(why, "the settings differ");
    mb_identity_free(&b);
    identify(obj, gltf, "--size 64", 2, NULL, &b);
    assert_int_equal(mb_identity_difference(&a, &b, why, sizeof why), 1);
    assert_non_null(strstr(why, "another build"));
    mb_identity_free(&b);

    /* This build's hash: stable, and not 0. */
    uint64_t build1 = 0, build2 = 0;
    mb_error err = {{0}};
    mb_test_check(mb_identity_build(NULL, &build1, &err), &err);
    mb_test_check(mb_identity_build(NULL, &build2, &err), &err);
    assert_int_equal(build1, build2);
    assert_int_not_equal(build1, 0);

    mb_identity_free(&a);
    free(obj), free(mtl), free(map), free(gltf), free(bin), free(img), free(absent);
}

static void test_record_is_read_not_the_file(void **state)
{
    (void)state;
    char *obj = path_of("once.obj"), *mtl = path_of("once.mtl");
    mb_test_write_text(obj, "mtllib once.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    mb_test_write_text(mtl, "newmtl m\nmap_Kd tex.png\n");
    mb_file_digests digests = {0};
    mb_mesh_references refs = {0};
    mb_error err = {{0}};
    mb_test_check(mb_mesh_references_list(obj, &digests, &refs, &err), &err);
    assert_int_equal(refs.count, 2); /* once.mtl, tex.png (via once.mtl) */
    assert_int_equal(refs.items[1].via, 0);
    assert_int_equal(digests.count, 2); /* both read whole, each with the names it holds */
    assert_true(digests.items[0].has_names);
    mb_mesh_references_free(&refs);

    /* Planted: the record's names and hash stand for the OBJ while it is unchanged. */
    free(digests.items[0].names);
    digests.items[0].names = strdup("planted.mtl");
    digests.items[0].names_size = strlen("planted.mtl") + 1;
    digests.items[0].hash = 42;
    mb_test_check(mb_mesh_references_list(obj, &digests, &refs, &err), &err);
    assert_int_equal(refs.count, 1);
    assert_non_null(strstr(refs.items[0].path, "planted.mtl"));
    mb_mesh_references_free(&refs);
    mb_identity id;
    identify(obj, NULL, NULL, 1, &digests, &id);
    assert_int_equal(id.files[0].hash, 42);
    assert_int_equal(id.file_count, 2);
    assert_int_equal(id.files[1].present, 0); /* planted.mtl is not there */
    mb_identity_free(&id);
    mb_file_digests_free(&digests);
    free(obj), free(mtl);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_files_references_and_differences),
        cmocka_unit_test(test_record_is_read_not_the_file),
    };
    return cmocka_run_group_tests(tests, setup, mb_test_scratch_teardown);
}
