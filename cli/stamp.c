/* stamp.c - incremental-bake stamps (cli/stamp.h). Each input's XXH3-64 comes from
 * core/file_digest.c: one sequential read of a 400 MB OBJ (see NOTES-batch.md for the measured
 * cost), none when the output guard already read the file whole. */
#define _POSIX_C_SOURCE 200809L
#include "cli/stamp.h"

#include "core/file_digest.h"

#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <xxhash.h>

static void hex64(uint64_t v, char out[17])
{
    snprintf(out, 17, "%016llx", (unsigned long long)v);
}

/* Adds the input's content hash. The combined stamp takes the hashes in the settings' order,
 * not the path strings, so the same job run from another working directory matches. */
static mb_result add_input(json_t *inputs, const char *path, const mb_file_digests *digests, XXH3_state_t *all,
                           mb_error *err)
{
    if (!path)
        return MB_OK;
    uint64_t h = 0;
    mb_result r = mb_file_hash(path, digests, &h, err);
    if (r != MB_OK)
        return r;
    char hex[17];
    hex64(h, hex);
    XXH3_64bits_update(all, hex, 16);
    json_object_set_new(inputs, path, json_string(hex));
    return MB_OK;
}

char *mb_stamp_settings(const json_t *job, int argc, char **argv)
{
    static const struct { const char *flag; int takes_value; } ignored[] = {
        {"--job", 1}, {"--threads", 1}, {"--progress", 1}, {"--quiet", 0}, {"--force", 0}, {"--skip-unchanged", 0}};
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

json_t *mb_stamp_compute(const bake_args *a, const char *settings, const mb_file_digests *digests, mb_result *result,
                         mb_error *err)
{
    if (!settings) {
        *result = mb_error_set(err, MB_ERR_NOMEM, "out of memory for the stamp's settings");
        return NULL;
    }
    json_t *inputs = json_object();
    XXH3_state_t *all = XXH3_createState();
    XXH3_64bits_reset(all);
    XXH3_64bits_update(all, MB_VERSION_STRING, sizeof MB_VERSION_STRING);
    XXH3_64bits_update(all, settings, strlen(settings) + 1);
    mb_result r = MB_OK;
    const char *meshes[3] = {a->low.path, a->high.path, a->cage.path};
    for (int i = 0; i < 3 && r == MB_OK; ++i)
        r = add_input(inputs, meshes[i], digests, all, err);
    for (int c = 0; c < MB_CH_COUNT && r == MB_OK; ++c)
        for (int k = 0; k < a->channels.source[c].image_count && r == MB_OK; ++k)
            r = add_input(inputs, a->channels.source[c].images[k].path, digests, all, err);
    for (int o = 0; o < a->output_count && r == MB_OK; ++o)
        for (int s = 0; s < 4 && r == MB_OK; ++s)
            for (int k = 0; k < a->outputs[o].overrides[s].image_count && r == MB_OK; ++k)
                r = add_input(inputs, a->outputs[o].overrides[s].images[k].path, digests, all, err);
    char settings_hex[17], stamp_hex[17];
    hex64(XXH3_64bits(settings, strlen(settings)), settings_hex);
    hex64(XXH3_64bits_digest(all), stamp_hex);
    XXH3_freeState(all);
    *result = r;
    if (r != MB_OK) {
        json_decref(inputs);
        return NULL;
    }
    return json_pack("{s:s, s:s, s:s, s:o, s:s}", "hash", "xxh3-64", "maskbake", MB_VERSION_STRING, "settings",
                     settings_hex, "inputs", inputs, "stamp", stamp_hex);
}

json_t *mb_stamp_of_bake(const bake_args *a, const mb_file_digests *digests)
{
    json_t *job = a->job ? json_load_file(a->job, 0, NULL) : NULL;
    if (a->job && !job)
        return NULL;
    char *settings = mb_stamp_settings(job, a->argc, a->argv);
    json_decref(job);
    mb_result r;
    json_t *stamp = mb_stamp_compute(a, settings, digests, &r, NULL);
    free(settings);
    return stamp;
}

static int join(char *buf, size_t size, const char *dir, const char *name)
{
    return snprintf(buf, size, "%s/%s", dir, name) < (int)size;
}

int mb_stamp_matches(const char *dir, const json_t *stamp)
{
    char path[PATH_MAX];
    if (!join(path, sizeof path, dir, "stamp.json"))
        return 0;
    json_t *old = json_load_file(path, 0, NULL);
    int same = old && json_equal(json_object_get(old, "stamp"), json_object_get(stamp, "stamp"));
    json_decref(old);
    if (!same || !join(path, sizeof path, dir, "report.json"))
        return 0;
    json_t *report = json_load_file(path, 0, NULL);
    const json_t *outputs = json_object_get(report, "outputs");
    size_t i;
    const json_t *o;
    struct stat st;
    same = json_is_array(outputs) && json_array_size(outputs) > 0;
    json_array_foreach(outputs, i, o) {
        /* every output is a file of dir; report.json names it as the run that wrote it did */
        const char *p = json_string_value(o), *base = p && strrchr(p, '/') ? strrchr(p, '/') + 1 : p;
        if (!base || !join(path, sizeof path, dir, base) || stat(path, &st) != 0)
            same = 0;
    }
    json_decref(report);
    return same;
}

mb_result mb_stamp_stage(const char *dir, const json_t *stamp, char *tmp, size_t tmp_size, mb_error *err)
{
    char path[PATH_MAX];
    if (!join(path, sizeof path, dir, "stamp.json") || !mb_temp_path(path, tmp, tmp_size)) {
        tmp[0] = 0;
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: path too long", dir);
    }
    if (json_dump_file(stamp, tmp, JSON_INDENT(2) | JSON_SORT_KEYS) != 0) {
        remove(tmp);
        tmp[0] = 0;
        return mb_error_set(err, MB_ERR_OUTPUT, "%s/stamp.json: write failed", dir);
    }
    return MB_OK;
}

mb_result mb_stamp_commit(const char *dir, const char *tmp, mb_error *err)
{
    char path[PATH_MAX];
    if (!join(path, sizeof path, dir, "stamp.json"))
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: path too long", dir);
    return mb_commit_file(tmp, path, err);
}

mb_result mb_stamp_write(const char *dir, const json_t *stamp, mb_error *err)
{
    char tmp[PATH_MAX];
    mb_result r = mb_stamp_stage(dir, stamp, tmp, sizeof tmp, err);
    return r == MB_OK ? mb_stamp_commit(dir, tmp, err) : r;
}

void mb_stamp_remove(const char *dir)
{
    char path[PATH_MAX];
    if (join(path, sizeof path, dir, "stamp.json"))
        remove(path);
}
