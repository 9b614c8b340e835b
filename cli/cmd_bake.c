/* cmd_bake.c - `maskbake bake`: read the settings (flags and job file, cli/bake_args.c), skip
 * a bake whose stamp matches, else run the bake job (cli/bake_job.c over maskbake/job.h). */
#define _XOPEN_SOURCE 700
#include "cli/bake_args.h"
#include "cli/bake_job.h"
#include "cli/cli.h"
#include "cli/stamp.h"
#include "maskbake/image.h"
#include "maskbake/output.h"

#include <stdio.h>

/* The bake, or with parts the merge of a sharded bake's parts in place of mb_bake. */
static int bake_run(int argc, char **argv, const mb_shard_parts *parts)
{
    double t_start = mb_seconds_now();
    bake_args a;
    int code = bake_args_parse(argc, argv, BAKE_CMD_BAKE, &a);
    if (code)
        return code == -1 ? 0 : code;
    if (parts)
        a.opts.shard_index = a.opts.shard_count = 0;
    a.argc = argc;
    a.argv = argv;
    /* The OpenImageIO module loads (0.4 s) while the inputs are hashed for the stamp and
     * scanned for the files they name; the bake waits for it after reading the meshes. A bake
     * that may be skipped starts it only once it is not. */
    if (bake_args_writes_images(&a) && !a.skip_unchanged)
        mb_image_module_load_start();
    /* Every bake takes its identity (cli/stamp.h): a whole bake's or a merge's outputs get it
     * as their stamp, as a batch job's do, so a later batch or --skip-unchanged skips it while
     * nothing changed; a shard's part records it for merge. Only a bake that may be skipped
     * needs it now; any other takes it after the output guard, reading each OBJ once for both. */
    json_t *stamp = NULL;
    if (parts)
        a.command_name = "merge"; /* its messages are merge's */
    if (a.skip_unchanged && !parts && !a.opts.shard_count)
        stamp = mb_stamp_of_bake(&a, NULL, &(mb_result){0}, NULL);
    a.stamp_after_guard = !stamp; /* without one yet, the bake takes it (or says why it cannot) */
    a.stamp = stamp;
    int up_to_date = 0;
    mb_error stamp_err = {{0}};
    const mb_result stamp_read = stamp ? mb_stamp_matches(a.out.path, stamp, &up_to_date, &stamp_err) : MB_OK;
    if (stamp_read != MB_OK) {
        code = mb_cli_fail("bake", stamp_read, &stamp_err);
    } else if (up_to_date) {
        if (!a.quiet)
            printf("maskbake bake: %s is up to date (its stamp matches the inputs and settings); nothing baked\n",
                   a.out.path);
        code = 0;
    } else {
        code = mb_bake_job_run(&a, t_start, NULL, NULL, parts); /* it waits for a started load */
    }
    json_decref(stamp);
    bake_args_free(&a);
    return code;
}

int mb_cmd_bake(int argc, char **argv)
{
    return bake_run(argc, argv, NULL);
}

int mb_cmd_bake_from_parts(int argc, char **argv, const mb_shard_parts *parts)
{
    return bake_run(argc, argv, parts);
}
