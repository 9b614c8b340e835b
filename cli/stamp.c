/* stamp.c - incremental-bake stamps (cli/stamp.h): the bake's identity (maskbake/output.h) of
 * a job's settings, as JSON. Each file's XXH3-64 comes from core/file_digest.c: one sequential
 * read of a 400 MB OBJ, none when the output guard already read the file whole. */
#define _POSIX_C_SOURCE 200809L
#include "cli/stamp.h"

#include "maskbake/output.h"

#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <xxhash.h>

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

char *mb_stamp_settings(const json_t *job, int argc, char **argv)
{
    static const struct { const char *flag; int takes_value; } ignored[] = {
        {"--job", 1},   {"--threads", 1}, {"--progress", 1},       {"--quiet", 0},
        {"--force", 0}, {"--out", 1},     {"--skip-unchanged", 0}, {"--shard", 1}};
    char *text = job ? json_dumps(job, JSON_COMPACT | JSON_SORT_KEYS) : strdup("");
    size_t len = text ? strlen(text) : 0;
    for (int i = 1; text && i < argc; ++i) {
        const char *arg = argv[i];
        size_t name_len = strcspn(arg, "=");
        int skip = 0;
        for (size_t k = 0; k < sizeof ignored / sizeof ignored[0] && !skip; ++k)
            if (strlen(ignored[k].flag) == name_len && !strncmp(arg, ignored[k].flag, name_len)) {
                skip = 1;
                i += ignored[k].takes_value && !arg[name_len] && i + 1 < argc; /* "--flag value" */
            }
        if (skip)
            continue;
        char *grown = realloc(text, len + strlen(arg) + 2);
        if (!grown) {
            free(text);
            return NULL;
        }
        text = grown;
        text[len++] = '\n'; /* a separator no flag holds */
        strcpy(text + len, arg);
        len += strlen(arg);
    }
    return text;
}

json_t *mb_stamp_compute(const bake_args *a, const char *settings, mb_file_digests *digests, uint64_t build,
                         mb_result *result, mb_error *err)
{
    if (!settings) {
        *result = mb_error_set(err, MB_ERR_NOMEM, "out of memory for the stamp's settings");
        return NULL;
    }
    size_t n = 0;
    for (int c = 0; c < MB_CH_COUNT; ++c)
        n += (size_t)a->channels.source[c].image_count;
    for (int o = 0; o < a->output_count; ++o)
        for (int s = 0; s < 4; ++s)
            n += (size_t)a->outputs[o].overrides[s].image_count;
    const char **images = malloc((n + 1) * sizeof *images);
    if (!images) {
        *result = mb_error_set(err, MB_ERR_NOMEM, "out of memory for the stamp's inputs");
        return NULL;
    }
    n = 0;
    for (int c = 0; c < MB_CH_COUNT; ++c)
        for (int k = 0; k < a->channels.source[c].image_count; ++k)
            images[n++] = a->channels.source[c].images[k].path;
    for (int o = 0; o < a->output_count; ++o)
        for (int s = 0; s < 4; ++s)
            for (int k = 0; k < a->outputs[o].overrides[s].image_count; ++k)
                images[n++] = a->outputs[o].overrides[s].images[k].path;
    mb_identity_options io = {.low = a->low.path, .high = a->high.path, .cage = a->cage.path, .images = images,
                              .image_count = n, .settings = settings, .build = build, .digests = digests};
    mb_identity id;
    *result = mb_identity_compute(&io, &id, err);
    free(images);
    if (*result != MB_OK)
        return NULL;
    json_t *stamp = mb_stamp_identity_json(&id);
    mb_identity_free(&id);
    if (!stamp)
        *result = mb_error_set(err, MB_ERR_NOMEM, "out of memory for the stamp");
    return stamp;
}

json_t *mb_stamp_of_bake(const bake_args *a, mb_file_digests *digests, mb_result *result, mb_error *err)
{
    json_error_t je;
    json_t *job = a->job ? json_load_file(a->job, 0, &je) : NULL;
    if (a->job && !job) {
        *result = mb_error_set(err, MB_ERR_INPUT, "%s: cannot read the job for the bake's identity: %s", a->job,
                               je.text);
        return NULL;
    }
    char *settings = mb_stamp_settings(job, a->argc, a->argv);
    json_decref(job);
    json_t *stamp = mb_stamp_compute(a, settings, digests, 0, result, err);
    free(settings);
    return stamp;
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
