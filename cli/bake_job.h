/* bake_job.h - one bake job from parsed settings, shared by `maskbake bake` and `maskbake batch`
 * (cli/cmd_bake.c, cli/cmd_batch.c). */
#ifndef MB_CLI_BAKE_JOB_H
#define MB_CLI_BAKE_JOB_H

#include "cli/bake_args.h"
#include "cli/shard.h"

/* Runs the bake the settings describe: checks inputs and outputs, loads, bakes, writes the
 * outputs and report.json, and prints the summary line (unless quiet) or the one-line error on
 * a->log (stderr unless a batch gave the job its own). Returns the command's exit code. *a
 * stays owned by the caller; t_start is when the run began (mb_seconds_now), for the report's
 * total seconds. loaded_high, when not NULL, is the high poly a->high names, already loaded (a
 * batch's shared mesh); scene, when not NULL, its scene built for these options
 * (mb_high_scene_build), traced instead of building one. Both stay the caller's and must
 * outlive the call. parts, when not NULL, are a sharded bake's parts: they replace mb_bake
 * (`maskbake merge`). Touches no process-wide state, so batch jobs run it in parallel threads. */
int mb_bake_job_run(bake_args *a, double t_start, const mb_mesh *loaded_high, const mb_high_scene *scene,
                    const shard_parts *parts);

/* Creates DIR and any missing parents (mkdir -p) and checks that it is a writable directory:
 * MB_ERR_OUTPUT naming the component that is not a directory or cannot be created. *created
 * (may be NULL) gets the length of the shortest prefix of DIR it created (0: none), so a bake
 * that fails can remove the folders it made. */
mb_result prepare_out_dir(const char *dir, size_t *created, mb_error *err);

#endif
