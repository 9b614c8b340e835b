/* job.c - `--job job.json`: a JSON object (read with jansson) whose keys are the option table's
 * (cli/bake_args.c) with underscores, channel sources under "channels" and the output list
 * under "outputs". Every problem is exit 3 naming the job file and the key path, e.g.
 * "job.json: outputs[1].channels.a: unknown signal 'normal-varience' (did you mean
 * 'normal-variance'?)". Relative paths in the job resolve against the job file's folder. */
#define _POSIX_C_SOURCE 200809L
#include "cli/bake_args.h"
#include "cli/cli.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int job_error(const bake_args *a, const char *message)
{
    fprintf(a->log ? a->log : stderr, "maskbake %s: %s\n", a->command_name, message);
    return 3;
}

/* The job's folder ("dir/job.json" -> "dir"; "job.json" -> NULL, the working directory). */
static char *folder_of(const char *path)
{
    const char *slash = strrchr(path, '/');
    if (!slash)
        return NULL;
    size_t n = slash == path ? 1 : (size_t)(slash - path);
    char *dir = malloc(n + 1);
    if (dir) {
        memcpy(dir, path, n);
        dir[n] = 0;
    }
    return dir;
}

static int unknown_key(const bake_args *a, const char *origin, const char *key, int in_channels)
{
    const char *const *keys = bake_job_keys(in_channels);
    size_t n = 0;
    while (keys[n])
        ++n;
    const char *near = mb_closest_name(key, keys, n);
    char message[1024];
    if (near)
        snprintf(message, sizeof message, "%s: unknown %s (did you mean '%s'?)", origin,
                 in_channels ? "channel" : "key", near);
    else if (in_channels)
        snprintf(message, sizeof message,
                 "%s: unknown channel (metallic, ao, detail_mask, smoothness, detail_albedo, detail_smoothness, "
                 "detail_normal)", origin);
    else
        snprintf(message, sizeof message, "%s: unknown key", origin);
    return job_error(a, message);
}

int bake_job_apply(const char *path, bake_args *a)
{
    json_error_t je;
    json_t *root = json_load_file(path, JSON_REJECT_DUPLICATES, &je);
    char message[1400];
    if (!root) {
        if (je.line < 1)
            snprintf(message, sizeof message, "%s: cannot read the job: %s", path, je.text);
        else
            snprintf(message, sizeof message, "%s:%d:%d: not valid JSON: %s", path, je.line, je.column, je.text);
        return job_error(a, message);
    }
    int code = 0;
    if (!json_is_object(root)) {
        snprintf(message, sizeof message, "%s: a job is a JSON object of settings", path);
        code = job_error(a, message);
    }
    free(a->job_dir);
    a->job_dir = folder_of(path);
    const char *key;
    json_t *value;
    char why[1200];
    json_object_foreach(root, key, value) {
        if (code)
            break;
        char origin[BAKE_ORIGIN_MAX];
        snprintf(origin, sizeof origin, "%s: %s", path, key);
        if (!strcmp(key, "channels")) {
            if (!json_is_object(value)) {
                snprintf(message, sizeof message, "%s: expected an object of channel sources", origin);
                code = job_error(a, message);
                break;
            }
            const char *ck;
            json_t *cv;
            json_object_foreach(value, ck, cv) {
                char sub[BAKE_ORIGIN_MAX];
                snprintf(sub, sizeof sub, "%s: channels.%s", path, ck);
                const bake_option *o = bake_option_for_key(ck, 1);
                if (!o) {
                    code = unknown_key(a, sub, ck, 1);
                    break;
                }
                if (bake_option_apply_json(o, a, cv, a->job_dir, sub, why, sizeof why)) {
                    code = job_error(a, why);
                    break;
                }
            }
            continue;
        }
        const bake_option *o = bake_option_for_key(key, 0);
        if (!o) {
            code = unknown_key(a, origin, key, 0);
            break;
        }
        if (bake_option_apply_json(o, a, value, a->job_dir, origin, why, sizeof why))
            code = job_error(a, why);
    }
    json_decref(root);
    return code;
}
