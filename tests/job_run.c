/* job_run.c - a whole bake into a folder through the public job API (maskbake/job.h), on the
 * well fixture: the maps, the glTF and report.json committed in one call and listed in the
 * result; texture sets per material; notes through the log callback, in the job keys' spelling
 * or the caller's (option_name, origins); the guard's refusal naming the caller's force hint,
 * nothing written; a cancelled run leaves no folder; zeroed options are a usage error. */
#define _GNU_SOURCE
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "maskbake/job.h"
#include "fixtures/fixtures.h"
#include "tests/test_util.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static char low_path[1024], low2_path[1024], high_path[1024];

/* What the log callback was told, one line per message. */
typedef struct said {
    char text[8192];
    int notes, warnings;
} said;

static void log_line(void *user, mb_job_message kind, const char *text)
{
    said *s = user;
    s->notes += kind == MB_JOB_NOTE;
    s->warnings += kind == MB_JOB_WARNING;
    size_t n = strlen(s->text);
    snprintf(s->text + n, sizeof s->text - n, "%s\n", text);
}

static void flag_spelling(void *user, const char *key, char *out, size_t size)
{
    (void)user;
    snprintf(out, size, "<%s>", key);
}

static int cancel_always(void *user)
{
    (void)user;
    return 1;
}

static int setup(void **state)
{
    (void)state;
    if (!mb_test_scratch_dir("job_run"))
        return -1;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    snprintf(low_path, sizeof low_path, "%s", mb_test_path("low.obj"));
    snprintf(low2_path, sizeof low2_path, "%s", mb_test_path("low2.obj"));
    snprintf(high_path, sizeof high_path, "%s", mb_test_path("high.ply"));
    if (mb_fixture_well(1, 1, 64, &low, &high, &err) != MB_OK || mb_mesh_save(low_path, &low, &err) != MB_OK ||
        mb_mesh_save(high_path, &high, &err) != MB_OK) {
        fprintf(stderr, "%s\n", err.message);
        return -1;
    }
    mb_mesh_free(&low);
    mb_mesh_free(&high);
    /* The low poly again, its first half of triangles material A, the rest B. */
    char *text = (char *)mb_test_read_file(low_path, NULL);
    int faces = 0, seen = 0;
    for (char *l = text; l && *l; l = strchr(l, '\n') ? strchr(l, '\n') + 1 : NULL)
        faces += l[0] == 'f' && l[1] == ' ';
    FILE *f = fopen(low2_path, "w");
    for (char *l = text; f && l && *l;) {
        char *end = strchr(l, '\n');
        const size_t len = end ? (size_t)(end - l + 1) : strlen(l);
        if (l[0] == 'f' && l[1] == ' ' && (seen == 0 || seen == faces / 2))
            fprintf(f, "usemtl %s\n", seen ? "B" : "A");
        seen += l[0] == 'f' && l[1] == ' ';
        fwrite(l, 1, len, f);
        l += len;
    }
    free(text);
    return f && fclose(f) == 0 && faces >= 2 ? 0 : -1;
}

/* The mask and ORM maps under their built-in file names, into outputs[2]. */
static void two_maps(mb_output outputs[2])
{
    const char *maps[2] = {"mask", "orm"}, *file = NULL;
    mb_error err = {{0}};
    memset(outputs, 0, 2 * sizeof *outputs);
    for (int i = 0; i < 2; ++i) {
        mb_custom_layout layout;
        mb_test_check(mb_output_builtin_init(maps[i], &outputs[i], &err), &err);
        assert_true(mb_output_builtin(maps[i], &layout, &file));
        outputs[i].name = strdup(file);
    }
}

static mb_job_options small_job(const char *low, const char *out, mb_output outputs[2], said *s)
{
    mb_job_options o = {.low.path = low, .high.path = high_path, .out.path = out, .outputs = outputs,
                        .output_count = 2, .gltf = 1, .log = log_line, .user = s};
    o.bake = mb_test_bake_options(32, 8);
    o.bake.padding = 2;
    return o;
}

static int lists(const mb_job_result *r, const char *name)
{
    for (size_t i = 0; i < r->file_count; ++i) {
        const char *slash = strrchr(r->files[i], '/');
        if (!strcmp(slash ? slash + 1 : r->files[i], name))
            return 1;
    }
    return 0;
}

static int exists(const char *dir, const char *name)
{
    char p[2048];
    struct stat st;
    snprintf(p, sizeof p, "%s/%s", dir, name);
    return stat(p, &st) == 0;
}

static void folder_bake(void **state)
{
    (void)state;
    mb_output outputs[2];
    two_maps(outputs);
    said s;
    memset(&s, 0, sizeof s);
    const char *out = mb_test_path("maps/nested");
    mb_job_options o = small_job(low_path, out, outputs, &s);
    mb_job_result r;
    mb_error err = {{0}};
    mb_test_check(mb_job_run(&o, &r, &err), &err);
    assert_int_equal(r.set_count, 1);
    assert_true(r.stats.covered_texels > 0 && r.stats.covered_texels <= 32 * 32);
    assert_int_equal(r.stats.miss_texels, 0);
    const char *files[] = {"mask.png", "orm.png", "model.gltf", "model.bin", "report.json"};
    for (size_t i = 0; i < sizeof files / sizeof *files; ++i) {
        assert_true(lists(&r, files[i]));
        assert_true(exists(out, files[i]));
    }
    assert_int_equal(r.file_count, 5);
    assert_true(exists(out, ".maskbake.owned"));
    assert_int_equal(mb_test_temp_files(out), 0);
    /* No metallic source: the note, in the job keys' spelling (the library's default). */
    assert_int_equal(s.notes, 1);
    assert_non_null(strstr(s.text, "set it with metallic 0 (not a metal), metallic 1"));
    assert_null(strstr(s.text, "--"));
    mb_job_result_free(&r);
    assert_int_equal(r.file_count, 0);

    /* The same folder again: maskbake's own files are replaced, nothing is refused. */
    mb_test_check(mb_job_run(&o, &r, &err), &err);
    mb_job_result_free(&r);
    for (int i = 0; i < 2; ++i)
        mb_output_free(&outputs[i]);
}

static void per_material_sets(void **state)
{
    (void)state;
    mb_output outputs[2];
    two_maps(outputs);
    said s;
    memset(&s, 0, sizeof s);
    const char *out = mb_test_path("sets");
    mb_job_options o = small_job(low2_path, out, outputs, &s);
    o.per_material = 1;
    mb_job_result r;
    mb_error err = {{0}};
    mb_test_check(mb_job_run(&o, &r, &err), &err);
    assert_int_equal(r.set_count, 2);
    const char *files[] = {"mask_A.png", "orm_A.png", "mask_B.png", "orm_B.png", "model.gltf", "report.json"};
    for (size_t i = 0; i < sizeof files / sizeof *files; ++i)
        assert_true(lists(&r, files[i]) && exists(out, files[i]));
    assert_false(exists(out, "mask.png"));

    /* Bake groups match parts of the whole low poly: with texture sets a usage error. */
    mb_job_result refused;
    o.groups = MB_JOB_GROUPS_NAME;
    assert_int_equal(mb_job_run(&o, &refused, &err), MB_ERR_USAGE);
    assert_non_null(strstr(err.message, "per_material and groups exclude each other"));
    o.groups = MB_JOB_GROUPS_NONE;

    /* The two sets together cover what the whole low poly covers. */
    mb_job_result whole;
    o.per_material = 0;
    o.out.path = mb_test_path("whole");
    mb_test_check(mb_job_run(&o, &whole, &err), &err);
    assert_int_equal(r.stats.covered_texels, whole.stats.covered_texels);
    mb_job_result_free(&whole);
    mb_job_result_free(&r);
    for (int i = 0; i < 2; ++i)
        mb_output_free(&outputs[i]);
}

static void spellings_and_origins(void **state)
{
    (void)state;
    mb_output outputs[2];
    two_maps(outputs);
    said s;
    memset(&s, 0, sizeof s);
    mb_job_options o = small_job(low_path, mb_test_path("spelled"), outputs, &s);
    o.option_name = flag_spelling;
    mb_job_result r;
    mb_error err = {{0}};
    mb_test_check(mb_job_run(&o, &r, &err), &err);
    assert_non_null(strstr(s.text, "set it with <metallic> 0 (not a metal), <metallic> 1"));
    mb_job_result_free(&r);

    /* A missing input is named with its origin: the key by default, else the caller's. */
    o.high.path = mb_test_path("missing.ply");
    assert_int_equal(mb_job_run(&o, &r, &err), MB_ERR_INPUT);
    assert_int_equal(strncmp(err.message, "high: ", 6), 0);
    assert_non_null(strstr(err.message, "missing.ply: cannot read"));
    o.high.origin = "the sculpt field";
    assert_int_equal(mb_job_run(&o, &r, &err), MB_ERR_INPUT);
    assert_int_equal(strncmp(err.message, "the sculpt field: ", 18), 0);

    /* Outputs that read the high poly without one: the setting named in the caller's spelling. */
    o.high.path = NULL;
    assert_int_equal(mb_job_run(&o, &r, &err), MB_ERR_USAGE);
    assert_int_equal(strncmp(err.message, "<high> is required", 18), 0);

    /* An output without a file name is a usage error naming it. */
    o.high.path = high_path;
    char *name = outputs[1].name;
    outputs[1].name = NULL;
    assert_int_equal(mb_job_run(&o, &r, &err), MB_ERR_USAGE);
    assert_string_equal(err.message, "outputs[1]: no file name (mb_output.name)");
    outputs[1].name = name;

    /* Zeroed options: nothing to bake, a usage error naming the setting. */
    mb_job_options none = {0};
    assert_int_equal(mb_job_run(&none, &r, &err), MB_ERR_USAGE);
    assert_string_equal(err.message, "low is required");
    for (int i = 0; i < 2; ++i)
        mb_output_free(&outputs[i]);
}

static void guard_names_the_hint(void **state)
{
    (void)state;
    mb_output outputs[2];
    two_maps(outputs);
    said s;
    memset(&s, 0, sizeof s);
    const char *out = mb_test_path("theirs");
    assert_int_equal(mkdir(out, 0777), 0);
    char mask[2048];
    snprintf(mask, sizeof mask, "%s/mask.png", out);
    mb_test_write_text(mask, "a user's file");
    mb_job_options o = small_job(low_path, out, outputs, &s);
    mb_job_result r;
    mb_error err = {{0}};
    assert_int_equal(mb_job_run(&o, &r, &err), MB_ERR_OUTPUT);
    assert_non_null(strstr(err.message, "mask.png: exists and maskbake did not write it"));
    assert_non_null(strstr(err.message, "; set force to replace it"));
    o.force_hint = "tick Replace";
    assert_int_equal(mb_job_run(&o, &r, &err), MB_ERR_OUTPUT);
    assert_non_null(strstr(err.message, "; tick Replace to replace it"));
    unsigned char *kept = mb_test_read_file(mask, NULL);
    assert_string_equal((char *)kept, "a user's file");
    free(kept);
    assert_false(exists(out, "orm.png") || exists(out, "report.json") || exists(out, ".maskbake.owned"));
    assert_int_equal(mb_test_temp_files(out), 0);
    o.force = 1;
    mb_test_check(mb_job_run(&o, &r, &err), &err);
    assert_true(lists(&r, "mask.png"));
    mb_job_result_free(&r);
    for (int i = 0; i < 2; ++i)
        mb_output_free(&outputs[i]);
}

static void cancelled_leaves_nothing(void **state)
{
    (void)state;
    mb_output outputs[2];
    two_maps(outputs);
    said s;
    memset(&s, 0, sizeof s);
    const char *top = mb_test_path("cancelled");
    char out[2048];
    snprintf(out, sizeof out, "%s/deeper", top);
    mb_job_options o = small_job(low_path, out, outputs, &s);
    o.bake.cancel = cancel_always;
    mb_job_result r;
    mb_error err = {{0}};
    assert_int_equal(mb_job_run(&o, &r, &err), MB_ERR_FAILED);
    assert_non_null(strstr(err.message, "stopped before its outputs were committed"));
    assert_int_equal(r.file_count, 0);
    struct stat st;
    assert_int_not_equal(stat(top, &st), 0); /* the folders it made are gone */
    for (int i = 0; i < 2; ++i)
        mb_output_free(&outputs[i]);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(folder_bake),
        cmocka_unit_test(per_material_sets),
        cmocka_unit_test(spellings_and_origins),
        cmocka_unit_test(guard_names_the_hint),
        cmocka_unit_test(cancelled_leaves_nothing),
    };
    return cmocka_run_group_tests(tests, setup, mb_test_scratch_teardown);
}
