/* output_set.c - output sets (maskbake/output.h): a commit moves the staged files in and records
 * them; ownership follows the recorded bytes, not the mtime; stale files of the set's group are
 * removed, other groups' kept; an interrupted commit (a journal left) is finished by the next
 * reader; nothing planted at a name (a file, a link) is followed or replaced without force. */
#define _GNU_SOURCE
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "maskbake/output.h"
#include "tests/test_util.h"
#include "core/files.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static char folder[1024];

/* A fresh folder NAME in the scratch directory, into `folder`. */
static const char *fresh(const char *name)
{
    snprintf(folder, sizeof folder, "%s", mb_test_path(name));
    mb_test_remove_tree(folder);
    assert_int_equal(mkdir(folder, 0777), 0);
    return folder;
}

static const char *in(const char *dir, const char *name)
{
    static char buf[4][1200];
    static int next;
    char *p = buf[next++ % 4];
    snprintf(p, sizeof buf[0], "%s/%s", dir, name);
    return p;
}

static void put(mb_output_set *s, const char *name, const char *text)
{
    mb_error err = {{0}};
    FILE *f = mb_output_set_fopen(s, name, 0, &err);
    if (!f)
        fail_msg("%s", err.message);
    fputs(text, f);
    assert_int_equal(fclose(f), 0);
}

/* Commits the files name=text... (NULL-terminated pairs) as group (NULL: bake) into dir. */
static const char *commit_hint; /* the set's force_hint; NULL: the default */

static mb_result commit(const char *dir, const char *group, int force, mb_error *err, ...)
{
    mb_output_set_options o = {.group = group, .force = force, .force_hint = commit_hint};
    mb_output_set *s = NULL;
    mb_result r = mb_output_set_begin(dir, &o, &s, err);
    if (r != MB_OK)
        return r;
    va_list ap;
    va_start(ap, err);
    for (const char *name; (name = va_arg(ap, const char *));)
        put(s, name, va_arg(ap, const char *));
    va_end(ap);
    r = mb_output_set_commit(s, err);
    mb_output_set_release(s);
    return r;
}

static char *text_of(const char *path)
{
    return (char *)mb_test_read_file(path, NULL);
}

static void expect_text(const char *path, const char *want)
{
    char *got = text_of(path);
    assert_string_equal(got, want);
    free(got);
}

static void test_commit_and_ownership(void **state)
{
    (void)state;
    const char *d = fresh("own");
    mb_error err = {{0}};
    mb_test_check(commit(d, NULL, 0, &err, "mask.png", "one", "report.json", "{}", NULL), &err);
    expect_text(in(d, "mask.png"), "one");
    assert_int_equal(mb_test_temp_files(d), 0); /* no staging folder, no temporary */
    char group[64];
    assert_int_equal(mb_output_dir_owner(d, "mask.png", group), MB_OUTPUT_OWNED);
    assert_string_equal(group, "bake");
    assert_int_equal(mb_output_dir_owner(d, "absent.png", NULL), MB_OUTPUT_ABSENT);
    /* a newer mtime alone changes nothing; other bytes make it the user's */
    assert_int_equal(utimensat(AT_FDCWD, in(d, "mask.png"), NULL, 0), 0);
    assert_int_equal(mb_output_dir_owner(d, "mask.png", NULL), MB_OUTPUT_OWNED);
    mb_test_write_text(in(d, "mask.png"), "two");
    assert_int_equal(mb_output_dir_owner(d, "mask.png", NULL), MB_OUTPUT_CHANGED);
    assert_int_equal(commit(d, NULL, 0, &err, "mask.png", "three", NULL), MB_ERR_OUTPUT);
    assert_non_null(strstr(err.message, "; set force to replace it")); /* the library's own hint */
    commit_hint = "use --force";
    assert_int_equal(commit(d, NULL, 0, &err, "mask.png", "three", NULL), MB_ERR_OUTPUT);
    commit_hint = NULL;
    assert_non_null(strstr(err.message, "; use --force to replace it")); /* the caller's */
    expect_text(in(d, "mask.png"), "two"); /* refused: the user's bytes stay */
    assert_int_equal(mb_test_temp_files(d), 0);
    mb_test_check(commit(d, NULL, 1, &err, "mask.png", "three", NULL), &err);
    expect_text(in(d, "mask.png"), "three");
    /* a file nobody recorded is foreign */
    mb_test_write_text(in(d, "notes.txt"), "mine");
    assert_int_equal(mb_output_dir_owner(d, "notes.txt", NULL), MB_OUTPUT_FOREIGN);
    assert_int_equal(commit(d, NULL, 0, &err, "notes.txt", "x", NULL), MB_ERR_OUTPUT);
    expect_text(in(d, "notes.txt"), "mine");
}

static void test_stale_files_and_groups(void **state)
{
    (void)state;
    const char *d = fresh("stale");
    mb_error err = {{0}};
    mb_test_check(commit(d, NULL, 0, &err, "mask.png", "m", "orm.png", "o", "ao.exr", "a", NULL), &err);
    mb_test_check(commit(d, "part-1-of-2", 0, &err, "part-1-of-2.exr", "p", NULL), &err);
    /* a user's edit makes ao.exr theirs: the narrower set leaves it, unlisted */
    mb_test_write_text(in(d, "ao.exr"), "edited");
    mb_test_check(commit(d, NULL, 0, &err, "mask.png", "m2", NULL), &err);
    assert_int_equal(access(in(d, "orm.png"), F_OK), -1); /* stale: removed */
    expect_text(in(d, "ao.exr"), "edited");
    assert_int_equal(mb_output_dir_owner(d, "ao.exr", NULL), MB_OUTPUT_FOREIGN);
    assert_int_equal(mb_output_dir_owner(d, "part-1-of-2.exr", NULL), MB_OUTPUT_OWNED); /* another group */
    /* the wider set again: orm.png is new, nothing refused */
    mb_test_check(commit(d, NULL, 0, &err, "mask.png", "m", "orm.png", "o", NULL), &err);
    expect_text(in(d, "orm.png"), "o");
    /* keep_stale keeps the group's earlier files, owned */
    mb_output_set_options o = {.keep_stale = 1};
    mb_output_set *s;
    mb_test_check(mb_output_set_begin(d, &o, &s, &err), &err);
    put(s, "mask.png", "m3");
    mb_test_check(mb_output_set_commit(s, &err), &err);
    mb_output_set_release(s);
    assert_int_equal(mb_output_dir_owner(d, "orm.png", NULL), MB_OUTPUT_OWNED);
    /* a set released without its commit leaves the folder as it was */
    mb_test_check(mb_output_set_begin(d, NULL, &s, &err), &err);
    put(s, "mask.png", "never");
    mb_output_set_release(s);
    expect_text(in(d, "mask.png"), "m3");
    assert_int_equal(mb_test_temp_files(d), 0);
}

static void test_interrupted_commit_is_finished(void **state)
{
    (void)state;
    const char *d = fresh("journal");
    mb_error err = {{0}};
    mb_test_check(commit(d, NULL, 0, &err, "mask.png", "old", "orm.png", "old-orm", NULL), &err);
    /* What a commit killed after its journal leaves: the journal, mask.png moved already,
     * report.json still staged, orm.png (stale) not removed yet. */
    assert_int_equal(mkdir(in(d, ".maskbake-1-abcdef"), 0700), 0);
    mb_test_write_text(in(d, ".maskbake-1-abcdef/report.json"), "{}");
    mb_test_write_text(in(d, "mask.png"), "new");
    uint64_t hm, sm, hr, sr, ho, so;
    mb_test_check(mb_output_file_hash(in(d, "mask.png"), &hm, &sm, &err), &err);
    mb_test_check(mb_output_file_hash(in(d, ".maskbake-1-abcdef/report.json"), &hr, &sr, &err), &err);
    mb_test_check(mb_output_file_hash(in(d, "orm.png"), &ho, &so, &err), &err);
    char journal[1024];
    snprintf(journal, sizeof journal,
             "maskbake commit 1\nstaging .maskbake-1-abcdef\nmove mask.png\nmove report.json\n"
             "remove bake %016llx %llu orm.png\nowned bake %016llx %llu mask.png\n"
             "owned bake %016llx %llu report.json\nend\n",
             (unsigned long long)ho, (unsigned long long)so, (unsigned long long)hm, (unsigned long long)sm,
             (unsigned long long)hr, (unsigned long long)sr);
    mb_test_write_text(in(d, MB_OUTPUT_JOURNAL), journal);
    mb_test_check(mb_output_dir_recover(d, &err), &err);
    assert_int_equal(access(in(d, MB_OUTPUT_JOURNAL), F_OK), -1);
    assert_int_equal(access(in(d, ".maskbake-1-abcdef"), F_OK), -1);
    assert_int_equal(access(in(d, "orm.png"), F_OK), -1);
    expect_text(in(d, "report.json"), "{}");
    assert_int_equal(mb_output_dir_owner(d, "mask.png", NULL), MB_OUTPUT_OWNED);
    assert_int_equal(mb_output_dir_owner(d, "report.json", NULL), MB_OUTPUT_OWNED);
    /* a journal that names a folder outside is refused, nothing removed */
    mb_test_write_text(in(d, MB_OUTPUT_JOURNAL), "maskbake commit 1\nstaging ../x\nend\n");
    assert_int_equal(mb_output_dir_recover(d, &err), MB_ERR_OUTPUT);
    assert_non_null(strstr(err.message, MB_OUTPUT_JOURNAL));
    unlink(in(d, MB_OUTPUT_JOURNAL));
}

static void test_links_are_never_followed(void **state)
{
    (void)state;
    const char *d = fresh("links");
    mb_error err = {{0}};
    const char *canary = mb_test_write_text(mb_test_path("canary"), "canary");
    assert_int_equal(symlink(canary, in(d, "mask.png")), 0);
    assert_int_equal(mb_output_dir_owner(d, "mask.png", NULL), MB_OUTPUT_FOREIGN);
    assert_int_equal(commit(d, NULL, 0, &err, "mask.png", "baked", NULL), MB_ERR_OUTPUT);
    mb_test_check(commit(d, NULL, 1, &err, "mask.png", "baked", NULL), &err); /* the link is replaced */
    struct stat st;
    assert_int_equal(lstat(in(d, "mask.png"), &st), 0);
    assert_true(S_ISREG(st.st_mode));
    expect_text(canary, "canary");
    /* a record or journal that is a link is not read through */
    unlink(in(d, MB_OUTPUT_RECORD));
    assert_int_equal(symlink(canary, in(d, MB_OUTPUT_RECORD)), 0);
    assert_int_equal(mb_output_dir_owner(d, "mask.png", NULL), MB_OUTPUT_FOREIGN);
    mb_test_check(commit(d, NULL, 1, &err, "mask.png", "again", NULL), &err);
    expect_text(canary, "canary");
    /* exclusive creation refuses a planted (even dangling) link */
    assert_int_equal(symlink(in(d, "nowhere"), in(d, "bake.log")), 0);
    assert_int_equal(mb_file_create_new(in(d, "bake.log"), &err), -1);
    assert_int_equal(access(in(d, "nowhere"), F_OK), -1);
    char tmp[1300];
    int fd = mb_temp_create(in(d, "stamp.json"), tmp, sizeof tmp, &err);
    assert_true(fd >= 0);
    assert_non_null(strstr(tmp, ".stamp.json.tmp-"));
    close(fd);
    unlink(tmp);
    /* names that are not a plain file of the folder */
    mb_output_set *s;
    mb_test_check(mb_output_set_begin(d, NULL, &s, &err), &err);
    assert_int_equal(mb_output_set_add(s, "../escape", 0, NULL, &err), MB_ERR_USAGE);
    assert_int_equal(mb_output_set_add(s, MB_OUTPUT_RECORD, 0, NULL, &err), MB_ERR_USAGE);
    mb_output_set_release(s);
}

static int setup_dir(void **state)
{
    (void)state;
    return mb_test_scratch_dir("output_set") ? 0 : -1;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_commit_and_ownership),
        cmocka_unit_test(test_stale_files_and_groups),
        cmocka_unit_test(test_interrupted_commit_is_finished),
        cmocka_unit_test(test_links_are_never_followed),
    };
    return cmocka_run_group_tests(tests, setup_dir, mb_test_scratch_teardown);
}
