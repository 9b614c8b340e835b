/* stamp.c - incremental-bake stamps of a job (cli/stamp.h): the bake's identity (maskbake/output.h)
 * of a job's settings; the stamp as JSON, its file and its check are output/stamp.c's. Each
 * file's XXH3-64 comes from core/file_digest.c: one sequential read of a 400 MB OBJ, none when
 * the output guard already read the file whole. */
#define _POSIX_C_SOURCE 200809L
#include "cli/stamp.h"

#include "cli/bake_job.h"

#include "maskbake/output.h"

#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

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
    bake_job_view v;
    bake_args_job(a, &v);
    json_t *stamp = NULL;
    *result = mb_job_identity(&v.o, settings, digests, build, &stamp, err);
    return stamp;
}

char *mb_stamp_settings_of_bake(const bake_args *a, mb_result *result, mb_error *err)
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
    if (!settings)
        *result = mb_error_set(err, MB_ERR_NOMEM, "out of memory for the stamp's settings");
    return settings;
}

json_t *mb_stamp_of_bake(const bake_args *a, mb_file_digests *digests, mb_result *result, mb_error *err)
{
    char *settings = mb_stamp_settings_of_bake(a, result, err);
    json_t *stamp = settings ? mb_stamp_compute(a, settings, digests, 0, result, err) : NULL;
    free(settings);
    return stamp;
}
