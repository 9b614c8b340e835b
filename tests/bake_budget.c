/* bake_budget.c - a bake that cannot fit is refused before anything is allocated, with the memory
 * it would need (bake/budget.h): under an address-space limit (RLIMIT_AS, set in a child process
 * so the test runner keeps its own), a map too large for the limit and a high poly whose scene
 * is too large are refused with "needs about X GiB, Y GiB available", and bakes that fit still
 * run. Without a limit, the estimate of a real bake covers the memory it touched, within 3x.
 * The high poly's textures count too: under one limit a bake reading a small roughness texture
 * runs and one reading a large texture is refused before decoding it, naming it and its size. */
#define _GNU_SOURCE
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "bake/budget.h"
#include "bake/plan.h"
#include "bake/raster.h"
#include "bake/scene.h"
#include "fixtures/fixtures.h"
#include "maskbake.h"
#include "maskbake/image.h"
#include "test_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

/* AddressSanitizer reserves terabytes of address space and changes what a bake allocates: an
 * address-space limit or an RSS measurement means nothing under it. */
#if defined(__SANITIZE_ADDRESS__)
#define SKIP_UNDER_ASAN() skip()
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SKIP_UNDER_ASAN() skip()
#endif
#endif
#ifndef SKIP_UNDER_ASAN
#define SKIP_UNDER_ASAN() ((void)0)
#endif

#define MIB ((uint64_t)1 << 20)
#define GIB ((double)(1u << 30))

/* A "Key: N kB" field of /proc/self/status in bytes. */
static uint64_t status_bytes(const char *key)
{
    FILE *f = fopen("/proc/self/status", "r");
    char line[256];
    unsigned long long kb = 0;
    size_t n = strlen(key);
    while (f && fgets(line, sizeof line, f))
        if (!strncmp(line, key, n) && line[n] == ':' && sscanf(line + n + 1, "%llu", &kb) == 1)
            break;
    if (f)
        fclose(f);
    return (uint64_t)kb * 1024u;
}

/* What a child reports back: the result code and message of the call under test, and figures. */
typedef struct child_report {
    int code;
    char message[sizeof(((mb_error *)0)->message)];
    double figure[2];
} child_report;

typedef void (*child_fn)(const void *arg, child_report *out);

/* Runs fn(arg) in a child process whose address space is limited to what it uses now plus
 * headroom bytes (no limit when headroom is 0); returns what the child reported. */
static child_report run_in_child(uint64_t headroom, child_fn fn, const void *arg)
{
    int fds[2];
    assert_int_equal(pipe(fds), 0);
    fflush(NULL);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        close(fds[0]);
        child_report r;
        memset(&r, 0, sizeof r);
        r.code = -1;
        if (headroom) {
            struct rlimit lim = {status_bytes("VmSize") + headroom, RLIM_INFINITY};
            if (setrlimit(RLIMIT_AS, &lim) != 0)
                _exit(3);
        }
        fn(arg, &r);
        ssize_t w = write(fds[1], &r, sizeof r);
        _exit(w == (ssize_t)sizeof r ? 0 : 4);
    }
    close(fds[1]);
    child_report r;
    memset(&r, 0, sizeof r);
    ssize_t got = read(fds[0], &r, sizeof r);
    close(fds[0]);
    int status = 0;
    waitpid(pid, &status, 0);
    assert_true(WIFEXITED(status));
    assert_int_equal(WEXITSTATUS(status), 0);
    assert_int_equal(got, (ssize_t)sizeof r);
    return r;
}

/* The X and Y of "needs about X GiB, Y GiB available"; asserts the message has that form. */
static void needs_and_available(const char *message, double *needs, double *available)
{
    const char *p = strstr(message, "needs about ");
    assert_non_null(p);
    assert_int_equal(sscanf(p, "needs about %lf GiB, %lf GiB available", needs, available), 2);
}

static void plan_at(const void *arg, child_report *out)
{
    const int size = *(const int *)arg;
    mb_bake_options o = mb_test_bake_options(size, 8);
    mb_bake_plan plan;
    mb_error err = {{0}};
    out->code = (int)mb_bake_plan_passes(NULL, &o, &plan, &err);
    snprintf(out->message, sizeof out->message, "%s", err.message);
}

static const int size_16384 = 16384, size_512 = 512, size_128 = 128;

/* fn(16384) under 256 MiB of headroom: refused with the need, naming the map. */
static child_report refused_at_16384(child_fn fn)
{
    child_report r = run_in_child(256 * MIB, fn, &size_16384);
    assert_int_equal(r.code, MB_ERR_NOMEM);
    assert_non_null(strstr(r.message, "bake: a 16384x16384 map needs about"));
    return r;
}

/* 16384^2 texels of AO need several GiB: refused under 256 MiB of headroom, naming the size,
 * with a need of at least the planes and masks (6 bytes a texel) and no more than 32 a texel. */
static void test_plan_refuses_a_map_that_cannot_fit(void **state)
{
    (void)state;
    SKIP_UNDER_ASAN();
    child_report r = refused_at_16384(plan_at);
    double needs, available;
    needs_and_available(r.message, &needs, &available);
    const double texels = 16384.0 * 16384.0;
    assert_true(needs >= 6 * texels / GIB && needs <= 32 * texels / GIB);
    assert_true(available <= 256.0 / 1024.0 + 0.01);
    /* the same limit takes a 512^2 plan */
    r = run_in_child(256 * MIB, plan_at, &size_512);
    assert_int_equal(r.code, MB_OK);
}

/* mb_bake itself refuses the map before allocating its planes (the budget's message, not the
 * planes' out-of-memory one), and under the same limit a small bake runs. */
static void bake_plane_at(const void *arg, child_report *out)
{
    const int size = *(const int *)arg;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    if (mb_fixture_plane(8, &low, &high, &err) != MB_OK)
        return;
    mb_bake_options o = mb_test_bake_options(size, 4);
    mb_bake_result res;
    out->code = (int)mb_bake(&low, &high, &o, &res, &err);
    snprintf(out->message, sizeof out->message, "%s", err.message);
    if (out->code == MB_OK)
        out->figure[0] = (double)res.stats.covered_texels;
    mb_bake_result_free(&res);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

static void test_bake_refuses_before_allocating(void **state)
{
    (void)state;
    SKIP_UNDER_ASAN();
    refused_at_16384(bake_plane_at);
    child_report r = run_in_child(256 * MIB, bake_plane_at, &size_128);
    assert_int_equal(r.code, MB_OK);
    assert_true(r.figure[0] == 128.0 * 128.0); /* the plane covers the whole map */
}

/* A 2M-triangle high poly under 64 MiB of headroom: the scene (over 100 bytes a triangle) is
 * refused by mb_scene_create before it allocates, naming the triangles. The mesh is made
 * before the fork, so the limit leaves 64 MiB beyond it. */
static void scene_of(const void *arg, child_report *out)
{
    mb_scene scene;
    mb_scene_options so = {.threads = 1};
    mb_error err = {{0}};
    out->code = (int)mb_scene_create(&scene, arg, &so, &err);
    snprintf(out->message, sizeof out->message, "%s", err.message);
    if (out->code == MB_OK)
        mb_scene_free(&scene);
}

static void test_scene_refuses_a_high_poly_that_cannot_fit(void **state)
{
    (void)state;
    SKIP_UNDER_ASAN();
    mb_mesh high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_plane(1000, NULL, &high, &err), &err);
    assert_int_equal(high.triangle_count, 2000000);
    child_report r = run_in_child(64 * MIB, scene_of, &high);
    mb_mesh_free(&high);
    assert_int_equal(r.code, MB_ERR_NOMEM);
    assert_non_null(strstr(r.message, "high poly: the scene of 2000000 triangles needs about"));
    double needs, available;
    needs_and_available(r.message, &needs, &available);
    assert_true(needs >= 100 * 2e6 / GIB && needs <= 200 * 2e6 / GIB);
    assert_true(available <= 64.0 / 1024.0 + 0.01);
}

/* Without a limit: the bytes a 2048^2 bake of half-covered AO adds to the peak RSS (the planes,
 * masks and padding it touched) are within [1/3, 1] of its estimate. */
static void bake_measured(const void *arg, child_report *out)
{
    (void)arg;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    if (mb_fixture_sculpt(20000, &low, &high, &err) != MB_OK)
        return;
    mb_bake_options o = mb_test_bake_options(2048, 1);
    o.padding = 16;
    mb_bake_stats st;
    memset(&st, 0, sizeof st);
    if (mb_bake_resolve_options(&o, &st, &err) != MB_OK)
        return;
    mb_memory_estimate e;
    mb_bake_estimate_memory(&st, &high, &e);
    FILE *f = fopen("/proc/self/clear_refs", "w"); /* resets VmHWM to VmRSS */
    if (!f || fputs("5", f) < 0 || fclose(f) != 0)
        return;
    const uint64_t before = status_bytes("VmRSS");
    mb_bake_result res;
    out->code = (int)mb_bake(&low, &high, &o, &res, &err);
    snprintf(out->message, sizeof out->message, "%s", err.message);
    out->figure[0] = (double)(status_bytes("VmHWM") - before);
    out->figure[1] = (double)e.total;
    mb_bake_result_free(&res);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

static void test_estimate_covers_a_real_bake(void **state)
{
    (void)state;
    SKIP_UNDER_ASAN();
    child_report r = run_in_child(0, bake_measured, NULL);
    assert_int_equal(r.code, MB_OK);
    const double measured = r.figure[0], estimated = r.figure[1];
    print_message("2048^2 AO bake: peak grew by %.1f MB, estimated %.1f MB\n", measured / 1e6, estimated / 1e6);
    assert_true(measured > 2048.0 * 2048.0 * 6); /* it did touch its planes and masks */
    assert_true(estimated >= measured);
    assert_true(estimated <= 3 * measured);
}

/* One grey row of an RGBA image (user: its width). */
static void grey_row(void *user, int y, float *row)
{
    (void)y;
    for (int i = 0; i < *(const int *)user * 4; ++i)
        row[i] = 0.5f;
}

/* A high poly to write: NAME.png (width x height RGBA grey), NAME.mtl (map_Pr reading its G)
 * and NAME.obj (the unit square, UVs x, y, the material's). */
typedef struct textured_high {
    const char *name;
    int width, height;
} textured_high;

/* Writes the files of arg (a textured_high) into the scratch directory: in a child process, so
 * the threads OpenImageIO's writer may start never meet a fork; code 0 when all were written. */
static void write_textured_high(const void *arg, child_report *out)
{
    const textured_high *t = arg;
    char png[96], mtl[96], obj[96], text[256];
    snprintf(png, sizeof png, "%s.png", t->name);
    snprintf(mtl, sizeof mtl, "%s.mtl", t->name);
    snprintf(obj, sizeof obj, "%s.obj", t->name);
    mb_image_write_options o = {.format = MB_FORMAT_U8, .no_dither = 1};
    mb_error err = {{0}};
    int width = t->width;
    out->code = (int)mb_image_write_rows(mb_test_path(png), t->width, t->height, 4, grey_row, &width, &o, &err);
    snprintf(out->message, sizeof out->message, "%s", err.message);
    snprintf(text, sizeof text, "newmtl scan\nmap_Pr -imfchan g %s\n", png);
    if (out->code == MB_OK && !mb_test_write_text(mb_test_path(mtl), text))
        out->code = -1;
    snprintf(text, sizeof text, "mtllib %s\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
             "usemtl scan\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\n", mtl);
    if (out->code == MB_OK && !mb_test_write_text(mb_test_path(obj), text))
        out->code = -1;
}

/* Writes t's files (write_textured_high) and returns the OBJ's path (static storage). */
static const char *textured_high_written(const textured_high *t)
{
    static char path[2][512];
    static int which;
    child_report r = run_in_child(0, write_textured_high, t);
    assert_int_equal(r.code, MB_OK);
    char obj[96];
    snprintf(obj, sizeof obj, "%s.obj", t->name);
    which ^= 1;
    snprintf(path[which], sizeof path[which], "%s", mb_test_path(obj));
    return path[which];
}

/* Bakes material.roughness of the high poly at path arg onto the unit square at 64^2; figure 0
 * the mean roughness. */
static void textured_bake(const void *arg, child_report *out)
{
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_unit_square(&low, 0);
    mb_load_options lo = {.skip_uvs = 1, .texture_uvs = 1};
    if (mb_mesh_load(arg, &lo, &high, &err) != MB_OK) {
        snprintf(out->message, sizeof out->message, "%s", err.message);
        mb_mesh_free(&low);
        return;
    }
    mb_bake_options o = mb_test_bake_options(64, 1);
    o.threads = 1;
    o.signals_given = 1;
    o.signals = MB_SIGNAL_BIT(MB_SIG_MATERIAL_ROUGHNESS);
    mb_bake_result res;
    out->code = (int)mb_bake(&low, &high, &o, &res, &err);
    snprintf(out->message, sizeof out->message, "%s", err.message);
    if (out->code == MB_OK) {
        double sum = 0;
        for (size_t t = 0; t < 64 * 64; ++t)
            sum += res.signals[MB_SIG_MATERIAL_ROUGHNESS][t];
        out->figure[0] = sum / (64 * 64);
    }
    mb_bake_result_free(&res);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* Under 384 MiB of headroom (OpenImageIO's reader threads take about 300 MiB of address space
 * for a 64^2 image): a 64^2 texture decodes and bakes its grey (code 128); a 4096^2 RGBA
 * one (341 MiB as floats with its MIP levels, and the texture system's 100) is refused before a
 * pixel is decoded, the message naming the file, its size and the need. (The image module is
 * loaded before the fork, by reading a header, so its code counts as used, not as headroom.) */
static void test_textures_count_in_the_budget(void **state)
{
    (void)state;
    SKIP_UNDER_ASAN();
    assert_non_null(mb_test_scratch_dir("bake_budget"));
    const textured_high small_high = {"small_texture", 64, 64}, large_high = {"large_texture", 4096, 4096};
    const char *small = textured_high_written(&small_high), *large = textured_high_written(&large_high);
    int w, h, c;
    mb_error err = {{0}};
    mb_test_check(mb_image_info(mb_test_path("small_texture.png"), &w, &h, &c, NULL, &err), &err); /* loads the module */
    child_report r = run_in_child(384 * MIB, textured_bake, small);
    if (r.code != MB_OK)
        print_message("%s\n", r.message);
    assert_int_equal(r.code, MB_OK);
    assert_true(fabs(r.figure[0] - 128.0 / 255.0) < 1e-6);
    r = run_in_child(384 * MIB, textured_bake, large);
    print_message("%s\n", r.message);
    assert_int_equal(r.code, MB_ERR_NOMEM);
    assert_non_null(strstr(r.message, "large_texture.png (4096x4096, 4 channels)"));
    double needs, available;
    const char *p = strstr(r.message, "need about ");
    assert_non_null(p);
    assert_int_equal(sscanf(p, "need about %lf GiB decoded, %lf GiB available", &needs, &available), 2);
    /* the image's floats and MIP levels, and the texture system's own resident memory */
    assert_true(fabs(needs - (4096.0 * 4096 * 4 * 4 * 4 / 3 + 100.0 * MIB) / GIB) < 0.01);
    assert_true(available <= 384.0 / 1024.0 + 0.01);
    mb_test_scratch_teardown(NULL);
}

/* The textures' rule: nothing without images; the sum of the images while it is under the
 * cache's limit beyond the largest; past that the limit and the largest; and the texture
 * system's own share once. */
static void test_texture_cache_bounds_the_estimate(void **state)
{
    (void)state;
    const uint64_t mib = MIB, system = MB_BUDGET_TEXTURE_SYSTEM_BYTES, cache = MB_TEXTURE_CACHE_MB * MIB;
    assert_int_equal(mb_budget_textures_bytes(0, 0), 0);
    assert_int_equal(mb_budget_texture_bytes(2048, 2048, 3), 64 * mib);
    assert_int_equal(mb_budget_textures_bytes(4 * 64 * mib, 64 * mib), system + 256 * mib);
    assert_int_equal(mb_budget_textures_bytes(40 * 256 * mib, 256 * mib), system + cache + 256 * mib);
}

/* The default footprint's refinement holds a row of refined texels' further positions a thread
 * (1008 beyond the first 16): counted in the thread buffers, a few megabytes a thread at 64-texel
 * tiles; a given count, which never refines, holds none. */
static void test_refinement_counts_in_the_budget(void **state)
{
    (void)state;
    mb_bake_options o;
    memset(&o, 0, sizeof o);
    o.width = o.height = 256;
    o.threads = 2;
    o.tile_size = 64;
    o.signals_given = 1;
    o.signals = MB_SIGNAL_BIT(MB_SIG_FILTERED_SMOOTHNESS);
    mb_bake_stats refining, given;
    mb_error err;
    assert_int_equal(mb_bake_resolve_options(&o, &refining, &err), MB_OK);
    o.footprint_samples = MB_FOOTPRINT_SAMPLES_DEFAULT;
    assert_int_equal(mb_bake_resolve_options(&o, &given, &err), MB_OK);
    assert_false(refining.footprint_everywhere);
    assert_true(given.footprint_everywhere);
    mb_memory_estimate a, b;
    mb_bake_estimate_memory(&refining, NULL, &a);
    mb_bake_estimate_memory(&given, NULL, &b);
    const uint64_t e = MB_FOOTPRINT_SAMPLES_REFINED - MB_FOOTPRINT_SAMPLES_DEFAULT;
    const uint64_t row = 2 * 64 * e * sizeof(mb_texel_sample); /* at least the row's samples, 2 threads */
    print_message("refinement adds %.2f MiB over 2 threads\n", (double)(a.threads - b.threads) / MIB);
    assert_true(a.threads >= b.threads + row);
    assert_true(a.threads - b.threads < 2 * 16 * MIB);
    assert_int_equal(a.texels, b.texels);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_plan_refuses_a_map_that_cannot_fit),
        cmocka_unit_test(test_bake_refuses_before_allocating),
        cmocka_unit_test(test_scene_refuses_a_high_poly_that_cannot_fit),
        cmocka_unit_test(test_estimate_covers_a_real_bake),
        cmocka_unit_test(test_textures_count_in_the_budget),
        cmocka_unit_test(test_texture_cache_bounds_the_estimate),
        cmocka_unit_test(test_refinement_counts_in_the_budget),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
