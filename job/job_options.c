/* job_options.c - a bake job's options resolved once, the caller's spellings of settings in
 * its messages, its inputs checked before any work, and its identity (maskbake/job.h). */
#define _POSIX_C_SOURCE 200809L
#include "job/job_internal.h"

#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static void output_origin(const mb_job_options *o, int i, char *out, size_t size);

mb_result job_resolve(const mb_job_options *o, mb_job_options *a, mb_output *outputs, mb_channel_sources *channels,
                      mb_error *err)
{
    *a = *o;
    if (!a->max_miss_given && a->max_miss == 0)
        a->max_miss = 0.5;
    if (!a->material)
        a->material = "";
    if (!a->udim_name)
        a->udim_name = "";
    if (!a->low_suffixes)
        a->low_suffixes = "";
    if (!a->high_suffixes)
        a->high_suffixes = "";
    if (!a->group_pairs)
        a->group_pairs = "";
    if (a->start_seconds == 0)
        a->start_seconds = mb_seconds_now();
    if (a->output_count < 0 || a->output_count > JOB_MAX_OUTPUTS || (a->output_count && !a->outputs))
        return mb_error_set(err, MB_ERR_USAGE, "%s: %d outputs (at most %d)", o->out.path ? o->out.path : "out",
                            a->output_count, JOB_MAX_OUTPUTS);
    if (!a->low.path)
        return mb_error_set(err, MB_ERR_USAGE, OPT("low") " is required");
    if (a->parts && !a->parts->merge)
        return mb_error_set(err, MB_ERR_USAGE, "%s: parts without a merge (mb_job_parts.merge)",
                            o->out.path ? o->out.path : "out");
    if (!a->out.path)
        return mb_error_set(err, MB_ERR_USAGE, OPT("out") " is required");
    for (int i = 0; i < a->output_count; ++i) {
        char origin[160];
        if (!o->outputs[i].name || !o->outputs[i].name[0]) {
            output_origin(o, i, origin, sizeof origin);
            return mb_error_set(err, MB_ERR_USAGE, "%s: no file name (mb_output.name)", origin);
        }
        outputs[i] = o->outputs[i];
    }
    a->outputs = outputs;
    if (a->gltf_output_count <= 0 || a->gltf_output_count > a->output_count)
        a->gltf_output_count = a->output_count;
    if (!a->channels) {
        mb_result r = mb_channel_sources_init(channels, err);
        if (r != MB_OK)
            return r;
        a->channels = channels;
    }
    if (!a->bake.signals_given) { /* exactly what the outputs' sources read */
        a->bake.signals = mb_outputs_signals(a->outputs, a->output_count, a->channels);
        a->bake.signals_given = 1;
    }
    if (a->base_smoothness_given) {
        a->bake.has_base_smoothness = 1;
        a->bake.base_smoothness = (float)a->base_smoothness;
    } else if (a->bake.has_base_smoothness) {
        a->base_smoothness = a->bake.base_smoothness;
    } else {
        a->base_smoothness = -1; /* report.json: not given */
    }
    if (a->normal_convention)
        a->bake.normal_convention = a->normal_convention;
    a->normal_convention = a->bake.normal_convention;
    return MB_OK;
}

void job_spell(const mb_job_options *a, const char *text, char *out, size_t size)
{
    size_t n = 0;
    if (!size)
        return;
    for (const char *p = text; *p && n + 1 < size;) {
        const char *end = *p == '\x1f' ? strchr(p + 1, '\x1f') : NULL;
        if (!end) {
            out[n++] = *p++;
            continue;
        }
        char key[64], name[64];
        snprintf(key, sizeof key, "%.*s", (int)(end - p - 1), p + 1);
        if (a->option_name)
            a->option_name(a->user, key, name, sizeof name);
        else
            snprintf(name, sizeof name, "%s", key);
        for (const char *q = name; *q && n + 1 < size; ++q)
            out[n++] = *q;
        p = end + 1;
    }
    out[n] = 0;
}

void job_say(const mb_job_options *a, mb_job_message kind, const char *text)
{
    if (!a->log)
        return;
    const size_t size = 2 * strlen(text) + 64; /* a spelling is at most a few bytes longer than its key */
    char *spelled = malloc(size);
    if (!spelled)
        return;
    job_spell(a, text, spelled, size);
    a->log(a->user, kind, spelled);
    free(spelled);
}

int job_parse_index(const char *text, long max, long *out)
{
    char *end = NULL;
    errno = 0;
    const long v = strtol(text, &end, 10);
    if (errno || end == text || *end || v < 0 || v > max)
        return 0;
    *out = v;
    return 1;
}

/* Does path (which need not exist yet) lie in or at the folder `folder`, both resolved as the
 * output guard resolves paths (mb_path_resolve)? */
static int lies_in_folder(const char *path, const char *folder)
{
    char p[PATH_MAX], f[PATH_MAX];
    if (!mb_path_resolve(path, p) || !mb_path_resolve(folder, f))
        return 0;
    const size_t n = strlen(f);
    return !strncmp(p, f, n) && (p[n] == '\0' || p[n] == '/' || !strcmp(f, "/"));
}

/* Where an input, a channel's source or an output came from, for messages. */
static const char *path_origin(const mb_job_path *p, const char *key)
{
    return p->origin ? p->origin : key;
}

static void channel_origin(const mb_job_options *o, int c, char *out, size_t size)
{
    if (o->channel_origins && o->channel_origins[c])
        snprintf(out, size, "%s", o->channel_origins[c]);
    else
        snprintf(out, size, "channels.%s", mb_channel_name((mb_channel)c));
}

static void output_origin(const mb_job_options *o, int i, char *out, size_t size)
{
    if (o->output_origins && o->output_origins[i])
        snprintf(out, size, "%s", o->output_origins[i]);
    else
        snprintf(out, size, "outputs[%d]", i);
}

static mb_result check_inputs(const mb_job_options *a, int needs_high, mb_error *err)
{
    const mb_job_path *paths[3] = {&a->low, &a->high, &a->cage};
    static const char *const keys[3] = {"low", "high", "cage"};
    for (int i = 0; i < 3; ++i)
        if (paths[i]->path && access(paths[i]->path, R_OK) != 0)
            return mb_error_set(err, MB_ERR_INPUT, "%s: %s: cannot read: %s", path_origin(paths[i], keys[i]),
                                paths[i]->path, strerror(errno));
    /* A part folder's every entry is read as a part: the bake's own files inside one would be
     * read back (or refused) by the next bake. */
    for (int i = 0; i < 3 && a->out.path; ++i) {
        struct stat st;
        if (paths[i]->path && stat(paths[i]->path, &st) == 0 && S_ISDIR(st.st_mode) &&
            lies_in_folder(a->out.path, paths[i]->path))
            return mb_error_set(err, MB_ERR_USAGE, "%s: %s lies inside the part folder %s (%s), whose every file is read "
                                "as a part: write the bake elsewhere", path_origin(&a->out, "out"), a->out.path,
                                paths[i]->path, path_origin(paths[i], keys[i]));
    }
    /* Images of every given source, read or not: a missing file is a mistake either way. */
    for (int c = 0; a->channels && c < MB_CH_COUNT + a->output_count * 4; ++c) {
        const mb_source_expr *e;
        char origin[160];
        if (c < MB_CH_COUNT) {
            e = &a->channels->source[c];
            channel_origin(a, c, origin, sizeof origin);
        } else {
            const int o = (c - MB_CH_COUNT) / 4, s = (c - MB_CH_COUNT) % 4;
            char of[140];
            e = &a->outputs[o].overrides[s];
            output_origin(a, o, of, sizeof of);
            snprintf(origin, sizeof origin, "%s.channels.%c", of, "rgba"[s]);
        }
        if (!e->image_count)
            continue;
        mb_source_image_set set;
        const mb_source_image_options io = {0, 0, 1};
        mb_error e2 = {{0}};
        mb_result r = mb_source_images_open(&set, &e, 1, &io, &e2);
        mb_source_images_free(&set);
        if (r != MB_OK)
            return mb_error_set(err, r, "%s: %s", origin, e2.message);
    }
    if (needs_high && !a->high.path)
        return mb_error_set(err, MB_ERR_USAGE, OPT("high") " is required: the outputs' sources read signals of the "
                            "high poly");
    return MB_OK;
}

mb_result mb_job_check_inputs(const mb_job_options *o, int needs_high, mb_error *err)
{
    mb_error e = {{0}};
    mb_result r = check_inputs(o, needs_high, &e);
    if (r != MB_OK && err)
        job_spell(o, e.message, err->message, sizeof err->message);
    return r;
}

mb_result mb_job_identity(const mb_job_options *a, const char *settings, mb_file_digests *digests, uint64_t build,
                          struct json_t **stamp, mb_error *err)
{
    *stamp = NULL;
    if (!settings)
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory for the stamp's settings");
    size_t n = 0;
    const mb_channel_sources *ch = a->channels;
    for (int c = 0; ch && c < MB_CH_COUNT; ++c)
        n += (size_t)ch->source[c].image_count;
    for (int o = 0; o < a->output_count; ++o)
        for (int s = 0; s < 4; ++s)
            n += (size_t)a->outputs[o].overrides[s].image_count;
    const char **images = malloc((n + 1) * sizeof *images);
    if (!images)
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory for the stamp's inputs");
    n = 0;
    for (int c = 0; ch && c < MB_CH_COUNT; ++c)
        for (int k = 0; k < ch->source[c].image_count; ++k)
            images[n++] = ch->source[c].images[k].path;
    for (int o = 0; o < a->output_count; ++o)
        for (int s = 0; s < 4; ++s)
            for (int k = 0; k < a->outputs[o].overrides[s].image_count; ++k)
                images[n++] = a->outputs[o].overrides[s].images[k].path;
    mb_identity_options io = {.low = a->low.path, .high = a->high.path, .cage = a->cage.path, .images = images,
                              .image_count = n, .settings = settings, .build = build, .digests = digests};
    mb_identity id;
    mb_result r = mb_identity_compute(&io, &id, err);
    free(images);
    if (r != MB_OK)
        return r;
    *stamp = mb_stamp_identity_json(&id);
    mb_identity_free(&id);
    return *stamp ? MB_OK : mb_error_set(err, MB_ERR_NOMEM, "out of memory for the stamp");
}
