/* bake_job.h - one bake job from parsed settings, shared by `maskbake bake`, `maskbake merge`
 * and `maskbake batch` (cli/bake_job.c): the settings as the library's job options
 * (maskbake/job.h), whose run does the work. */
#ifndef MB_CLI_BAKE_JOB_H
#define MB_CLI_BAKE_JOB_H

#include "cli/bake_args.h"
#include "maskbake/job.h"
#include "maskbake/shard.h"

/* The job options of parsed settings, with the arrays of origins they point at. */
typedef struct bake_job_view {
    mb_job_options o;
    const char *channel_origins[MB_CH_COUNT];
    const char *output_origins[BAKE_MAX_OUTPUTS];
} bake_job_view;

/* Fills *v from *a (which it points into, so a must outlive v): inputs with their origins, the
 * settings, the command's spellings (bake_option_spelling, "use --force"). No callbacks but the
 * spelling's. */
void bake_args_job(const bake_args *a, bake_job_view *v);

/* An mb_job_options.option_name: a job key as its flag ("ray_front" -> "--ray-front"). */
void bake_option_spelling(void *user, const char *key, char *out, size_t size);

/* Runs the bake the settings describe (mb_job_run) with progress and messages on a->log
 * (stderr unless a batch gave the job its own), then prints the summary line (unless quiet) or
 * the one-line error. Returns the command's exit code. *a stays owned by the caller; t_start is
 * when the run began (mb_seconds_now), for the report's total seconds. loaded_high, when not
 * NULL, is the high poly a->high names, already loaded (a batch's shared mesh); scene, when not
 * NULL, its scene built for these options, traced instead of building one. Both stay the
 * caller's and must outlive the call. parts, when not NULL, are a sharded bake's parts: they
 * replace the bake (`maskbake merge`). Touches no process-wide state but the stop signal's, so
 * batch jobs run it in parallel threads. */
int mb_bake_job_run(bake_args *a, double t_start, const mb_mesh *loaded_high, const mb_high_scene *scene,
                    const mb_shard_parts *parts);

/* `maskbake bake` with argv whose bake is the merge of parts (cli/cmd_bake.c): the outputs,
 * report and checks of an unsharded bake, the high poly never read. */
int mb_cmd_bake_from_parts(int argc, char **argv, const mb_shard_parts *parts);

#endif
