/* stamp.c - a bake's identity as JSON (maskbake/output.h): the stamp an output folder keeps in
 * stamp.json and a shard's part records, read back and checked, and whether a folder's stamp
 * and outputs still match. */
#define _POSIX_C_SOURCE 200809L
#include "maskbake/output.h"

#include <jansson.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static void hex64(uint64_t v, char out[17])
{
    snprintf(out, 17, "%016llx", (unsigned long long)v);
}

static int read_hex64(const json_t *v, uint64_t *out)
{
    const char *text = json_string_value(v);
    char *end;
    if (!text || strlen(text) != 16)
        return 0;
    *out = strtoull(text, &end, 16);
    return *end == 0;
}

json_t *mb_stamp_identity_json(const mb_identity *id)
{
    char hex[17];
    json_t *inputs = json_object(), *files = json_array();
    for (size_t i = 0; i < id->file_count; ++i) {
        const mb_identity_file *f = &id->files[i];
        hex64(f->hash, hex);
        json_object_set_new(inputs, f->path, json_string(f->present ? hex : "absent"));
        json_array_append_new(files, json_pack("{s:s, s:s, s:b, s:s}", "path", f->path, "role",
                                               mb_identity_role_name(f->role), "referenced", f->referenced,
                                               "xxh3", f->present ? hex : "absent"));
    }
    char build[17], settings[17], stamp[17];
    hex64(id->build, build);
    hex64(id->settings, settings);
    hex64(id->hash, stamp);
    return json_pack("{s:s, s:s, s:s, s:s, s:o, s:o, s:s}", "hash", "xxh3-64", "maskbake", MB_VERSION_STRING, "build",
                     build, "settings", settings, "inputs", inputs, "files", files, "stamp", stamp);
}

mb_result mb_stamp_identity_read(const json_t *o, mb_identity *id, mb_error *err)
{
    memset(id, 0, sizeof *id);
    const json_t *files = json_object_get(o, "files"), *f;
    if (!read_hex64(json_object_get(o, "stamp"), &id->hash) || !read_hex64(json_object_get(o, "build"), &id->build) ||
        !read_hex64(json_object_get(o, "settings"), &id->settings) || !json_is_array(files))
        return mb_error_set(err, MB_ERR_INPUT, "no identity (stamp, build, settings, files)");
    if (!(id->files = calloc(json_array_size(files) + 1, sizeof *id->files)))
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory reading an identity");
    size_t i;
    json_array_foreach(files, i, f) {
        mb_identity_file *g = &id->files[id->file_count];
        const char *path = json_string_value(json_object_get(f, "path"));
        const char *role = json_string_value(json_object_get(f, "role"));
        const json_t *hash = json_object_get(f, "xxh3");
        g->role = MB_IDENTITY_ROLE_COUNT;
        for (int k = 0; role && k < MB_IDENTITY_ROLE_COUNT; ++k)
            if (!strcmp(role, mb_identity_role_name((mb_identity_role)k)))
                g->role = (mb_identity_role)k;
        g->referenced = json_is_true(json_object_get(f, "referenced"));
        g->present = !json_is_string(hash) || strcmp(json_string_value(hash), "absent");
        if (!path || g->role == MB_IDENTITY_ROLE_COUNT || (g->present && !read_hex64(hash, &g->hash)) ||
            !(g->path = strdup(path))) {
            mb_identity_free(id);
            return mb_error_set(err, MB_ERR_INPUT, "identity file %zu is malformed", i);
        }
        ++id->file_count;
    }
    if (mb_identity_combine(id) != id->hash) {
        mb_identity_free(id);
        return mb_error_set(err, MB_ERR_INPUT, "the identity's parts do not make its stamp");
    }
    return MB_OK;
}

static int join(char *buf, size_t size, const char *dir, const char *name)
{
    return snprintf(buf, size, "%s/%s", dir, name) < (int)size;
}

/* Reads dir/name, a JSON file a bake wrote, into *doc (NULL when there is none). One that is
 * there but does not parse (malformed, or nested deeper than jansson's 2048 levels) is
 * MB_ERR_INPUT naming it: it is not a stamp that differs, and a rebake over it would only be
 * refused at its commit (the record owns other bytes). */
static mb_result load_own_json(const char *dir, const char *name, json_t **doc, mb_error *err)
{
    char path[PATH_MAX];
    struct stat st;
    *doc = NULL;
    if (!join(path, sizeof path, dir, name))
        return mb_error_set(err, MB_ERR_INPUT, "%s: path too long", dir);
    if (lstat(path, &st) != 0)
        return MB_OK;
    json_error_t je;
    if (!(*doc = json_load_file(path, 0, &je)))
        return je.line < 1 ? mb_error_set(err, MB_ERR_INPUT, "%s: cannot read: %s", path, je.text)
                           : mb_error_set(err, MB_ERR_INPUT, "%s:%d:%d: not valid JSON: %s (move it away)", path,
                                          je.line, je.column, je.text);
    return MB_OK;
}

mb_result mb_stamp_matches(const char *dir, const json_t *stamp, int *matches, mb_error *err)
{
    char path[PATH_MAX];
    *matches = 0;
    /* An interrupted commit is finished first, so the stamp read is its set's (a folder that
     * cannot be recovered is the bake's own error to give). */
    if (mb_output_dir_recover(dir, NULL) != MB_OK)
        return MB_OK;
    json_t *old = NULL, *report = NULL;
    mb_result r = load_own_json(dir, "stamp.json", &old, err);
    int same = r == MB_OK && old && json_equal(json_object_get(old, "stamp"), json_object_get(stamp, "stamp"));
    json_decref(old);
    if (!same || (r = load_own_json(dir, "report.json", &report, err)) != MB_OK)
        return r;
    const json_t *outputs = json_object_get(report, "outputs");
    size_t i;
    const json_t *o;
    struct stat st;
    same = json_is_array(outputs) && json_array_size(outputs) > 0;
    const int recorded = join(path, sizeof path, dir, MB_OUTPUT_RECORD) && lstat(path, &st) == 0;
    json_array_foreach(outputs, i, o) {
        /* every output is a file of dir; report.json names it as the run that wrote it did.
         * Where the folder's record exists, each must still hold the bytes it was committed with. */
        const char *p = json_string_value(o), *base = p && strrchr(p, '/') ? strrchr(p, '/') + 1 : p;
        if (!base || !join(path, sizeof path, dir, base) || stat(path, &st) != 0 ||
            (recorded && mb_output_dir_owner(dir, base, NULL) != MB_OUTPUT_OWNED))
            same = 0;
    }
    json_decref(report);
    *matches = same;
    return MB_OK;
}

mb_result mb_stamp_write_file(const char *path, const json_t *stamp, mb_error *err)
{
    int fd = mb_file_create_new(path, err);
    FILE *f = fd >= 0 ? fdopen(fd, "w") : NULL;
    if (fd >= 0 && !f)
        close(fd);
    int bad = !f || json_dumpf(stamp, f, JSON_INDENT(2) | JSON_SORT_KEYS) != 0;
    bad |= f && fclose(f) != 0;
    if (bad) {
        if (fd >= 0)
            remove(path);
        return fd >= 0 ? mb_error_set(err, MB_ERR_OUTPUT, "%s: write failed", path) : MB_ERR_OUTPUT;
    }
    return MB_OK;
}
