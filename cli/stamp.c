/* stamp.c - incremental-bake stamps of a job (cli/stamp.h): the bake's identity (maskbake/output.h)
 * of a job's settings; the stamp as JSON, its file and its check are output/stamp.c's. Each
 * file's XXH3-64 comes from core/file_digest.c: one sequential read of a 400 MB OBJ, none when
 * the output guard already read the file whole. */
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
