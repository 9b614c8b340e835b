/* bake_job.c - one bake job of `maskbake bake`, `maskbake merge` and `maskbake batch`: the
 * parsed settings as the library's job options (maskbake/job.h) with the command's spellings
 * of them, its progress and messages on the run's log, the run, then the summary line or the
 * one-line error and the exit code. */
#define _POSIX_C_SOURCE 200809L
#include "cli/bake_job.h"

#include "cli/cli.h"
#include "cli/progress.h"
#include "cli/shard_args.h"
#include "cli/stamp.h"
#include "cli/stop.h"
#include "maskbake/image.h"

#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void bake_args_job(const bake_args *a, bake_job_view *v)
{
    memset(v, 0, sizeof *v);
    mb_job_options *o = &v->o;
    const bake_path *paths[4] = {&a->low, &a->high, &a->cage, &a->out};
    mb_job_path *to[4] = {&o->low, &o->high, &o->cage, &o->out};
    for (int i = 0; i < 4; ++i) {
        to[i]->path = paths[i]->path;
        to[i]->origin = paths[i]->path ? paths[i]->origin : NULL;
    }
    o->bake = a->opts;
    o->max_miss = a->max_miss;
    o->max_miss_given = 1;
    o->uv_set = a->uv_set;
    o->material = a->material;
    o->per_material = a->per_material;
    o->udim = a->udim;
    o->udim_name = a->udim_name;
    o->groups = (mb_job_groups)a->groups;
    o->ao_scope = (mb_ao_scope)a->ao_scope;
    o->low_suffixes = a->low_suffixes;
    o->high_suffixes = a->high_suffixes;
    o->group_pairs = a->group_pairs;
    o->base_smoothness = a->base_smoothness;
    o->base_smoothness_given = a->base_smoothness >= 0;
    o->normal_convention = a->normal_convention;
    o->channels = &a->channels;
    for (int c = 0; c < MB_CH_COUNT; ++c)
        v->channel_origins[c] = a->channel_origin[c];
    o->channel_origins = v->channel_origins;
    o->outputs = a->outputs;
    o->output_count = a->output_count;
    for (int i = 0; i < a->output_count; ++i)
        v->output_origins[i] = a->output_origin[i];
    o->output_origins = v->output_origins;
    o->gltf_output_count = a->exr_first;
    o->gltf = a->want_gltf;
    o->glb = a->glb;
    o->channels_exr = a->channels_exr;
    o->preview = a->preview;
    o->report_html = a->report_html;
    o->force = a->force;
    o->force_hint = MB_CLI_FORCE_HINT;
    o->stamp = a->stamp;
    o->option_name = bake_option_spelling;
}

void bake_option_spelling(void *user, const char *key, char *out, size_t size)
{
    (void)user;
    int n = snprintf(out, size, "--%s", key);
    for (int i = 2; i < n && (size_t)i < size; ++i)
        if (out[i] == '_')
            out[i] = '-';
}

/* What one run of a job needs beside its options: the settings, its progress rendering. */
typedef struct bake_cli {
    const bake_args *a;
    mb_progress progress;
} bake_cli;

/* A note or warning on the run's log, once: a line of text, or with --progress=json a JSON
 * object {"note": ...} / {"warning": ...} so the stream stays machine-readable. */
static void tell(void *user, mb_job_message message, const char *text)
{
    mb_progress *progress = &((bake_cli *)user)->progress;
    const char *kind = message == MB_JOB_NOTE ? "note" : "warning";
    mb_progress_finish(progress);
    if (progress->mode == MB_PROGRESS_JSON && progress->log == progress->out) {
        json_t *o = json_object();
        json_object_set_new(o, kind, json_string(text));
        char *line = json_dumps(o, JSON_COMPACT);
        if (line)
            fprintf(progress->log, "%s\n", line);
        free(line);
        json_decref(o);
    } else {
        fprintf(progress->log, "maskbake bake: %s: %s\n", kind, text);
    }
}

static void stop_reason(void *user, char *out, size_t size)
{
    (void)user;
    const int sig = mb_stop_signal();
    if (sig)
        snprintf(out, size, " by signal %d", sig);
}

static mb_result write_part(void *user, const mb_bake_result *res, const double lo[2][3], const double hi[2][3],
                            const json_t *identity, mb_output_set *set, mb_error *err)
{
    const bake_args *a = ((bake_cli *)user)->a;
    if (!a->argv)
        return mb_error_set(err, MB_ERR_USAGE, "%s: a shard of a batch job (use maskbake batch --shard-jobs, or "
                            "maskbake bake --shard)", a->out.path);
    shard_args recorded;
    if (shard_args_make(a->argc, a->argv, &recorded))
        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory recording the shard's arguments", a->out.path);
    const mb_shard_part_options po = {a->out.path, recorded.args, recorded.count, recorded.key, recorded.key_size,
                                      identity};
    mb_result r = mb_shard_write_part(&po, res, lo, hi, set, err);
    shard_args_free(&recorded);
    return r;
}

static double percent(uint64_t part, uint64_t whole)
{
    return whole ? 100.0 * (double)part / (double)whole : 0.0;
}

int mb_bake_job_run(bake_args *a, double t_start, const mb_mesh *loaded_high, const mb_high_scene *scene,
                    const mb_shard_parts *parts)
{
    FILE *log = a->log ? a->log : stderr;
    bake_cli cli = {a, {0}};
    if (a->progress_stream)
        mb_progress_init_shared(&cli.progress, a->progress_stream, a->progress_job, log);
    else
        mb_progress_init(&cli.progress, a->progress, log);
    bake_job_view v;
    bake_args_job(a, &v);
    mb_job_options *o = &v.o;
    o->start_seconds = t_start;
    o->bake.progress = mb_progress_update;
    o->bake.progress_user = &cli.progress;
    if (!o->bake.cancel) /* a batch job's is the batch's; a bake's own, its stop signals */
        o->bake.cancel = mb_stop_requested;
    o->log = tell;
    o->stop_reason = stop_reason;
    o->user = &cli;
    o->high_mesh = loaded_high;
    o->high_scene = scene;
    o->part_writer = (mb_job_part_writer){write_part, &cli};
    mb_job_parts merged;
    if (parts) {
        mb_shard_parts_job(parts, &merged);
        o->parts = &merged;
    }
    /* Without a stamp yet (a bake that is not --skip-unchanged), the run takes the identity
     * itself, just after the output guard, whose reads of the OBJ inputs hash them on the way. */
    char *settings = NULL;
    mb_error err = {{0}};
    mb_result r = MB_OK;
    if (!a->stamp && a->stamp_after_guard)
        o->identity_settings = settings = mb_stamp_settings_of_bake(a, &r, &err);
    mb_job_result res = {0};
    if (r == MB_OK)
        r = mb_job_run(o, &res, &err);
    else
        mb_image_module_load_wait(); /* the run, which waits for a started load, did not start */
    free(settings);
    mb_progress_finish(&cli.progress);
    if (r != MB_OK)
        return mb_cli_fail_to(log, a->command_name ? a->command_name : "bake", r, &err);
    const mb_bake_stats *sum = &res.stats;
    char sets_said[64] = "";
    if (a->per_material || a->udim)
        snprintf(sets_said, sizeof sets_said, "%d %s%s of ", res.set_count,
                 a->per_material && a->udim ? "texture set" : a->udim ? "tile" : "material", res.set_count == 1 ? "" : "s");
    if (!a->quiet && !a->opts.shard_count) /* a shard's part is not the bake */
        printf("maskbake bake: %s%dx%d, %llu of %llu texels covered (%.1f%% missed, %.1f%% overlapping), %.2f Mrays in "
               "%.2f s -> %s\n",
               sets_said, sum->width, sum->height, (unsigned long long)sum->covered_texels,
               (unsigned long long)sum->texels, percent(sum->miss_texels, sum->covered_texels),
               percent(sum->overlap_texels, sum->covered_texels),
               (double)(sum->rays_ao + sum->rays_projection + sum->rays_thickness) * 1e-6, mb_seconds_now() - t_start,
               a->out.path);
    mb_job_result_free(&res);
    return 0;
}
