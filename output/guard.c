/* guard.c - the output guard (maskbake/output.h): list every file the inputs reference
 * (mesh/references.h), then refuse outputs that land on one of them or on a file maskbake did
 * not write. */
#define _XOPEN_SOURCE 700 /* realpath */
#include "maskbake/output.h"

#include "core/file_digest.h"
#include "mesh/references.h"

#include <ctype.h>
#include <errno.h>
#include <jansson.h>
#include <limits.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

/* A file no output may replace: where it is (or would be created), and who names it. */
typedef struct guarded_file {
    char resolved[PATH_MAX];
    char *name;        /* as written in the referencing input, or the input's own path */
    const char *input; /* the input that references it; NULL when it is an input itself */
    const char *via;   /* the referenced file that names it (an OBJ's .mtl), or NULL */
} guarded_file;

typedef struct guard_list {
    guarded_file *files;
    size_t count, cap;
    int out_of_memory;
    mb_file_digests *digests; /* the hashes of the files read whole, or NULL */
    mb_mesh_references *refs; /* each input's references (the names the messages quote) */
    size_t ref_count;
} guard_list;

static void guard_list_free(guard_list *l)
{
    for (size_t i = 0; i < l->count; ++i)
        free(l->files[i].name);
    free(l->files);
    for (size_t i = 0; i < l->ref_count; ++i)
        mb_mesh_references_free(&l->refs[i]);
    free(l->refs);
    memset(l, 0, sizeof *l);
}

int mb_path_resolve(const char *path, char *out)
{
    if (realpath(path, out))
        return 1;
    char buf[PATH_MAX];
    size_t n = strlen(path);
    if (n == 0 || n >= sizeof buf)
        return 0;
    memcpy(buf, path, n + 1);
    while (n > 1 && buf[n - 1] == '/')
        buf[--n] = 0;
    char *slash = strrchr(buf, '/');
    const char *base = slash ? slash + 1 : buf;
    if (!slash && (!strcmp(base, ".") || !strcmp(base, "..")))
        return 0;
    char parent[PATH_MAX];
    if (!slash)
        strcpy(parent, ".");
    else if (slash == buf)
        strcpy(parent, "/");
    else {
        *slash = 0;
        strcpy(parent, buf);
    }
    if (!mb_path_resolve(parent, out))
        return 0;
    if (!strcmp(base, "."))
        return 1;
    if (!strcmp(base, "..")) {
        char *last = strrchr(out, '/');
        if (last && last != out)
            *last = 0;
        else
            strcpy(out, "/");
        return 1;
    }
    size_t len = strlen(out), base_len = strlen(base);
    if (len > 1)
        out[len++] = '/'; /* "/" is the one resolved path that ends in a slash */
    if (len + base_len + 1 > PATH_MAX)
        return 0;
    memcpy(out + len, base, base_len + 1);
    return 1;
}

/* Adds the file at path, named name in messages, as a file of input (NULL: an input itself). An
 * unresolvable path (too long) is skipped: no output can be written at a path that long either. */
static void add_file(guard_list *l, const char *path, const char *name, const char *input, const char *via)
{
    if (!*path || l->out_of_memory)
        return;
    if (l->count == l->cap) {
        size_t cap = l->cap ? 2 * l->cap : 16;
        guarded_file *grown = realloc(l->files, cap * sizeof *grown);
        if (!grown) {
            l->out_of_memory = 1;
            return;
        }
        l->files = grown;
        l->cap = cap;
    }
    guarded_file *f = &l->files[l->count];
    if (!mb_path_resolve(path, f->resolved))
        return;
    if (!(f->name = strdup(name))) {
        l->out_of_memory = 1;
        return;
    }
    f->input = input;
    f->via = via;
    ++l->count;
}

static const char *base_of(const char *path)
{
    const char *slash = strrchr(path, '/');
    return slash ? slash + 1 : path;
}

/* Adds the files input references (mesh/references.h), kept in l->refs for their names. */
static mb_result add_referenced_files(guard_list *l, const char *input, mb_error *err)
{
    mb_mesh_references *refs = &l->refs[l->ref_count++];
    mb_result r = mb_mesh_references_list(input, l->digests, refs, err);
    for (size_t i = 0; r == MB_OK && i < refs->count; ++i) {
        const mb_mesh_reference *f = &refs->items[i];
        add_file(l, f->path, f->name, input, f->via >= 0 ? refs->items[f->via].name : NULL);
    }
    return r;
}

/* ---------------------------------------------------------------- the two rules */

/* Rule 1 for the files listed so far. */
static mb_result check_collisions(const guard_list *l, const char *const *outputs, size_t count,
                                  mb_error *err)
{
    for (size_t o = 0; o < count; ++o) {
        char out[PATH_MAX];
        if (!outputs[o] || !mb_path_resolve(outputs[o], out))
            continue;
        for (size_t i = 0; i < l->count; ++i) {
            const guarded_file *f = &l->files[i];
            if (strcmp(out, f->resolved))
                continue;
            if (!f->input)
                return mb_error_set(err, MB_ERR_USAGE,
                                    "%s: the output would overwrite the input %s; write the outputs elsewhere",
                                    outputs[o], f->name);
            return mb_error_set(err, MB_ERR_USAGE,
                                "%s: the output would overwrite %s, which the input %s references%s%s%s; "
                                "write the outputs elsewhere",
                                outputs[o], f->name, f->input, f->via ? " (through " : "",
                                f->via ? f->via : "", f->via ? ")" : "");
        }
    }
    return MB_OK;
}

static int newer(const struct timespec *a, const struct timespec *b)
{
    return a->tv_sec > b->tv_sec || (a->tv_sec == b->tv_sec && a->tv_nsec > b->tv_nsec);
}

typedef enum ownership { NOT_LISTED, CHANGED_SINCE, WRITTEN_BY_BAKE } ownership;

/* Whether maskbake owns path: the folder's record of its output sets lists it with its bytes
 * (maskbake/output.h). A folder without a record, baked by an older maskbake, is judged by its
 * report.json: a maskbake report that lists path's file name, and the file (st) not newer. */
static ownership bake_ownership(const char *path, const struct stat *st)
{
    char dir[PATH_MAX], report[PATH_MAX];
    mb_reference_dir(path, dir);
    struct stat rst;
    if (snprintf(report, sizeof report, "%s/" MB_OUTPUT_RECORD, dir) >= (int)sizeof report)
        return NOT_LISTED;
    if (lstat(report, &rst) == 0) {
        mb_output_owner own = mb_output_dir_owner(dir, base_of(path), NULL);
        return own == MB_OUTPUT_OWNED ? WRITTEN_BY_BAKE : own == MB_OUTPUT_CHANGED ? CHANGED_SINCE : NOT_LISTED;
    }
    if (snprintf(report, sizeof report, "%s/report.json", dir) >= (int)sizeof report)
        return NOT_LISTED;
    if (stat(report, &rst) != 0 || !S_ISREG(rst.st_mode))
        return NOT_LISTED;
    json_t *root = json_load_file(report, 0, NULL);
    json_t *outputs = json_object_get(root, "outputs"), *item;
    ownership own = NOT_LISTED;
    size_t i;
    if (json_is_string(json_object_get(root, "version")) && json_is_array(outputs))
        json_array_foreach(outputs, i, item) {
            const char *listed = json_string_value(item);
            if (listed && !strcmp(base_of(listed), base_of(path))) {
                own = newer(&st->st_mtim, &rst.st_mtim) ? CHANGED_SINCE : WRITTEN_BY_BAKE;
                break;
            }
        }
    json_decref(root);
    return own;
}

mb_result mb_output_guard_replacements(const char *const *outputs, size_t count, const char *force_hint,
                                       mb_error *err)
{
    size_t blocked = 0, first = 0;
    ownership first_own = NOT_LISTED;
    for (size_t o = 0; o < count; ++o) {
        struct stat st;
        char dir[PATH_MAX];
        if (!outputs[o])
            continue;
        mb_reference_dir(outputs[o], dir);
        mb_result r = mb_output_dir_recover(dir, err); /* an interrupted commit is finished first */
        if (r != MB_OK)
            return r;
        if (lstat(outputs[o], &st) != 0)
            continue; /* nothing there */
        ownership own = NOT_LISTED; /* a directory or a dangling symlink is never a bake's */
        if (stat(outputs[o], &st) == 0 && S_ISREG(st.st_mode))
            own = bake_ownership(outputs[o], &st);
        if (own == WRITTEN_BY_BAKE)
            continue;
        if (blocked++ == 0) {
            first = o;
            first_own = own;
        }
    }
    if (!blocked)
        return MB_OK;
    char more[64] = "";
    if (blocked > 1)
        snprintf(more, sizeof more, " (and %zu more output%s)", blocked - 1, blocked > 2 ? "s" : "");
    return mb_error_set(err, MB_ERR_OUTPUT,
                        first_own == CHANGED_SINCE
                            ? "%s: changed since the maskbake bake that wrote it (not the bytes it "
                              "recorded)%s; %s to replace it"
                            : "%s: exists and maskbake did not write it (no record of it beside it)%s; "
                              "%s to replace it",
                        outputs[first], more, force_hint ? force_hint : MB_OUTPUT_FORCE_HINT);
}

mb_result mb_output_guard_check(const char *const *inputs, size_t input_count,
                                const char *const *outputs, size_t output_count, int force,
                                const char *force_hint, mb_file_digests *digests, mb_error *err)
{
    guard_list l = {0};
    l.digests = digests;
    mb_result r = MB_OK;
    /* The inputs themselves first, so an output named like an input is refused even when the
     * input cannot be parsed (a mesh with the wrong extension). */
    for (size_t i = 0; i < input_count; ++i)
        if (inputs[i])
            add_file(&l, inputs[i], inputs[i], NULL, NULL);
    if (!l.out_of_memory && (r = check_collisions(&l, outputs, output_count, err)) != MB_OK)
        goto done;
    if (input_count && !(l.refs = calloc(input_count, sizeof *l.refs)))
        l.out_of_memory = 1;
    for (size_t i = 0; i < input_count && r == MB_OK && l.refs; ++i)
        if (inputs[i])
            r = add_referenced_files(&l, inputs[i], err);
    if (r != MB_OK)
        goto done;
    if (l.out_of_memory) {
        r = mb_error_set(err, MB_ERR_NOMEM, "out of memory listing the files the inputs reference");
        goto done;
    }
    if ((r = check_collisions(&l, outputs, output_count, err)) != MB_OK)
        goto done;
    if (!force)
        r = mb_output_guard_replacements(outputs, output_count, force_hint, err);
done:
    guard_list_free(&l);
    return r;
}

/* ---------------------------------------------------------------- staged files */

#define STAGE_SETS 4 /* folders one command writes its own files into (a batch: 2) */

struct mb_output_stage {
    char group[64], follow[NAME_MAX + 1], force_hint[128];
    int force, count;
    struct {
        char resolved[PATH_MAX];
        mb_output_set *set;
    } sets[STAGE_SETS];
};

mb_result mb_output_guard_may_replace(const char *path, int allowed, int force, const char *force_hint,
                                      mb_error *err)
{
    char dir[PATH_MAX];
    struct stat st;
    mb_reference_dir(path, dir);
    mb_result r = mb_output_dir_recover(dir, err);
    if (r != MB_OK || force || allowed || lstat(path, &st) != 0)
        return r;
    const mb_output_owner own = mb_output_dir_owner(dir, base_of(path), NULL);
    if (own == MB_OUTPUT_OWNED)
        return MB_OK;
    return mb_error_set(err, MB_ERR_OUTPUT,
                        own == MB_OUTPUT_CHANGED
                            ? "%s: changed since the maskbake run that wrote it (not the bytes %s/" MB_OUTPUT_RECORD
                              " records); %s to replace it"
                            : "%s: exists and maskbake did not write it (%s/" MB_OUTPUT_RECORD
                              " does not list it); %s to replace it",
                        path, dir, force_hint ? force_hint : MB_OUTPUT_FORCE_HINT);
}

mb_output_stage *mb_output_stage_new(const char *group, const char *follow, int force, const char *force_hint)
{
    mb_output_stage *st = calloc(1, sizeof *st);
    if (st) {
        snprintf(st->group, sizeof st->group, "%s", group);
        snprintf(st->follow, sizeof st->follow, "%s", follow ? follow : "");
        snprintf(st->force_hint, sizeof st->force_hint, "%s", force_hint ? force_hint : "");
        st->force = force;
    }
    return st;
}

mb_result mb_output_stage_add(mb_output_stage *st, const char *path, int allowed, const char **staged, mb_error *err)
{
    char dir[PATH_MAX], resolved[PATH_MAX];
    struct stat lst;
    mb_reference_dir(path, dir);
    if (!mb_path_resolve(dir, resolved))
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: cannot resolve its folder", path);
    mb_result r = mb_output_guard_may_replace(path, allowed, st->force, st->force_hint[0] ? st->force_hint : NULL, err);
    if (r != MB_OK)
        return r;
    int k = 0;
    while (k < st->count && strcmp(st->sets[k].resolved, resolved))
        ++k;
    if (k == st->count) {
        if (k == STAGE_SETS)
            return mb_error_set(err, MB_ERR_USAGE, "%s: files in more than %d folders", path, STAGE_SETS);
        char group[64];
        const mb_output_owner follow = st->follow[0] ? mb_output_dir_owner(dir, st->follow, group) : MB_OUTPUT_ABSENT;
        mb_output_set_options so = {0};
        so.group = follow == MB_OUTPUT_OWNED || follow == MB_OUTPUT_CHANGED ? group : st->group;
        so.force = st->force;
        so.keep_stale = 1;
        so.force_hint = st->force_hint[0] ? st->force_hint : NULL;
        if ((r = mb_output_set_begin(dir, &so, &st->sets[k].set, err)) != MB_OK)
            return r;
        snprintf(st->sets[k].resolved, sizeof st->sets[k].resolved, "%s", resolved);
        ++st->count;
    }
    /* allowed by the caller: the commit may replace what the record does not own */
    const unsigned flags = allowed && lstat(path, &lst) == 0 &&
                                   mb_output_dir_owner(dir, base_of(path), NULL) != MB_OUTPUT_OWNED
                               ? MB_OUTPUT_FILE_FORCE
                               : 0;
    return mb_output_set_add(st->sets[k].set, base_of(path), flags, staged, err);
}

mb_result mb_output_stage_commit(mb_output_stage *st, mb_error *err)
{
    mb_result r = MB_OK;
    for (int k = 0; k < st->count && r == MB_OK; ++k)
        r = mb_output_set_commit(st->sets[k].set, err);
    return r;
}

void mb_output_stage_free(mb_output_stage *st)
{
    if (!st)
        return;
    for (int k = 0; k < st->count; ++k)
        mb_output_set_release(st->sets[k].set);
    free(st);
}
