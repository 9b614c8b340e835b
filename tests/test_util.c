/* test_util.c - the shared test scaffolding (see test_util.h). */
#define _XOPEN_SOURCE 700
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <ftw.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "test_util.h"

/* One scratch directory per test binary: the tests are single-threaded cmocka programs, and
 * the pid keeps concurrent ctest runs (-j, several build trees) apart. */
static char scratch[1024];

const char *mb_test_scratch_dir(const char *name)
{
    const char *base = getenv("MB_TEST_TMP");
    if (!base || !*base)
        base = "/tmp";
    mkdir(base, 0777); /* usually made by CMake already */
    int n = snprintf(scratch, sizeof scratch, "%s/%s-%ld", base, name, (long)getpid());
    /* A directory left by an earlier process with the same pid is stale: start empty. */
    if (n < 0 || n >= (int)sizeof scratch || mb_test_remove_tree(scratch) != 0 || mkdir(scratch, 0777) != 0) {
        scratch[0] = 0;
        return NULL;
    }
    return scratch;
}

const char *mb_test_scratch(void) { return scratch; }

const char *mb_test_path(const char *name)
{
    static char buf[8][1200];
    static int next;
    char *p = buf[next++ & 7];
    snprintf(p, sizeof buf[0], "%s/%s", scratch, name);
    return p;
}

const char *mb_test_write_file(const char *path, const void *data, size_t size)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        fail_msg("cannot create %s", path);
    assert_int_equal(fwrite(data, 1, size, f), size);
    assert_int_equal(fclose(f), 0);
    return path;
}

const char *mb_test_write_text(const char *path, const char *text)
{
    return mb_test_write_file(path, text, strlen(text));
}

unsigned char *mb_test_read_file(const char *path, size_t *size)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        fail_msg("cannot open %s", path);
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    assert_true(n >= 0);
    unsigned char *data = malloc((size_t)n + 1);
    assert_non_null(data);
    assert_int_equal(fread(data, 1, (size_t)n, f), (size_t)n);
    fclose(f);
    data[n] = 0;
    if (size)
        *size = (size_t)n;
    return data;
}

int mb_test_temp_files(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d)
        fail_msg("cannot open directory %s", dir);
    int count = 0;
    for (struct dirent *e; (e = readdir(d));)
        count += strstr(e->d_name, ".tmp-") != NULL || !strncmp(e->d_name, ".maskbake-", 10);
    closedir(d);
    return count;
}

static int remove_entry(const char *path, const struct stat *st, int flag, struct FTW *ftw)
{
    (void)st, (void)flag, (void)ftw;
    return remove(path);
}

int mb_test_remove_tree(const char *dir)
{
    struct stat st;
    if (!dir || !*dir || lstat(dir, &st) != 0)
        return 0;
    return nftw(dir, remove_entry, 16, FTW_DEPTH | FTW_PHYS);
}

int mb_test_scratch_teardown(void **state)
{
    (void)state;
    mb_test_remove_tree(scratch);
    return 0;
}

void mb_test_check(mb_result result, const mb_error *err)
{
    if (result != MB_OK)
        fail_msg("result %d: %s", (int)result, err ? err->message : "");
}

mb_bake_options mb_test_bake_options(int size, int samples)
{
    mb_bake_options o;
    memset(&o, 0, sizeof o);
    o.width = o.height = size;
    o.samples = samples;
    o.padding = MB_PADDING_NONE;
    o.seed = 7;
    o.threads = 2;
    return o;
}

void mb_test_unit_square(mb_mesh *m, double z)
{
    mb_error err = {{0}};
    mb_test_check(mb_mesh_alloc(m, 4, 2, 0, 0, 1, &err), &err);
    const double p[12] = {0, 0, z, 1, 0, z, 1, 1, z, 0, 1, z};
    const uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
    memcpy(m->positions, p, sizeof p);
    memcpy(m->indices, idx, sizeof idx);
    for (int c = 0; c < 6; ++c) {
        m->uvs[2 * c] = (float)p[3 * idx[c]];
        m->uvs[2 * c + 1] = (float)p[3 * idx[c] + 1];
    }
}

void mb_test_same_planes(const mb_bake_result *a, const mb_bake_result *b)
{
    for (int s = 0; s < MB_SIG_COUNT; ++s)
        if (a->signals[s]) {
            assert_non_null(b->signals[s]);
            assert_memory_equal(a->signals[s], b->signals[s], (size_t)a->width * (size_t)a->height * sizeof(float));
        }
}
