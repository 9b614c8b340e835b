/* cmd_merge.c - `maskbake merge PARTS... --out DIR`: checks that the parts of a sharded bake
 * belong together (one identity, each image its JSON's) and that the inputs are unchanged, then
 * runs the write stage of `maskbake bake` on their assembled, padded planes, with the arguments
 * the parts were baked with and merge's own --force (maskbake/shard.h, cli/shard_args.h). */
#define _XOPEN_SOURCE 700
#include "cli/cli.h"
#include "cli/bake_job.h"
#include "cli/shard_args.h"
#include "maskbake/shard.h"

#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define CMD "merge"

static void usage(FILE *f)
{
    fprintf(f,
            "usage: maskbake merge PARTS... --out DIR [--threads N] [--progress MODE] [--quiet] [--force]\n\n"
            "Assembles the parts of 'maskbake bake ... --shard K/N' (DIR/part-K-of-N.json or .exr, or a folder\n"
            "holding parts, every K of 1..N once) into the outputs an unsharded bake writes, bit for bit,\n"
            "padding included, with report.json (the parts' counts summed) and a stamp.json of their own.\n"
            "The parts must share one identity (the same bytes read, settings and build of maskbake), each\n"
            "image must be the one its part's JSON names, and the inputs on disk must still be those the\n"
            "shards read; the bake's arguments come from the parts and its relative paths resolve in the\n"
            "directory the parts were baked in. Nothing a shard was given carries over: replacing files no\n"
            "maskbake bake wrote needs merge's own --force.\n\n"
            "  --out DIR        output directory                           [required]\n"
            "  --threads N, --progress MODE, --quiet, --force   as for 'maskbake bake'\n\n"
            "Exit codes: 0 ok, 1 the work failed, 2 usage, 3 parts that are unreadable or do not agree,\n"
            "4 output not written.\n");
}

int mb_cmd_merge(int argc, char **argv)
{
    char **paths = calloc((size_t)argc, sizeof *paths);
    const char **extra = calloc((size_t)argc, sizeof *extra);
    const char *out = NULL;
    int path_count = 0, extra_count = 0, code = 0;
    if (!paths || !extra)
        code = mb_cli_fail(CMD, MB_ERR_NOMEM, NULL);
    for (int i = 1; i < argc && !code; ++i) {
        const char *arg = argv[i];
        if (!strcmp(arg, "--help") || !strcmp(arg, "-h")) {
            usage(stdout);
            code = -1;
        } else if (!strcmp(arg, "--out") || !strcmp(arg, "--threads") || !strcmp(arg, "--progress")) {
            if (i + 1 >= argc)
                code = mb_cli_usage_error(CMD, "%s needs a value", arg);
            else if (!strcmp(arg, "--out"))
                out = argv[++i];
            else
                extra[extra_count++] = arg, extra[extra_count++] = argv[++i];
        } else if (!strncmp(arg, "--out=", 6)) {
            out = arg + 6;
        } else if (!strcmp(arg, "--quiet") || !strcmp(arg, "--force") || !strncmp(arg, "--threads=", 10) ||
                   !strncmp(arg, "--progress=", 11)) {
            extra[extra_count++] = arg;
        } else if (!strncmp(arg, "--", 2)) {
            code = mb_cli_usage_error(CMD, "unknown option '%s'", arg);
        } else {
            paths[path_count++] = argv[i];
        }
    }
    if (!code && !out)
        code = mb_cli_usage_error(CMD, "--out DIR is required");
    if (!code && !path_count)
        code = mb_cli_usage_error(CMD, "no parts given");
    mb_shard_parts *parts = NULL;
    mb_error err = {{0}};
    mb_result r = MB_OK;
    if (!code && (r = mb_shard_parts_open((const char *const *)paths, path_count, &parts, &err)) != MB_OK)
        code = mb_cli_fail(CMD, r, &err);

    /* The parts' relative paths are relative to where they were baked; --out to here. */
    char abs_out[PATH_MAX + 2];
    const char *const *args = NULL, *cwd = NULL;
    int arg_count = 0;
    if (!code)
        args = mb_shard_parts_args(parts, &arg_count, &cwd);
    if (!code) {
        char here[PATH_MAX];
        if (out[0] == '/')
            snprintf(abs_out, sizeof abs_out, "%s", out);
        else if (!getcwd(here, sizeof here) || snprintf(abs_out, sizeof abs_out, "%s/%s", here, out) >= (int)sizeof abs_out)
            code = mb_cli_fail(CMD, mb_error_set(&err, MB_ERR_OUTPUT, "%s: path too long", out), &err);
    }
    if (!code && cwd && cwd[0] && chdir(cwd) != 0)
        code = mb_cli_fail(CMD, mb_error_set(&err, MB_ERR_INPUT, "%s: cannot enter the directory the parts were "
                                             "baked in: %s", cwd, strerror(errno)), &err);
    if (!code) {
        char **bake_argv = calloc((size_t)(arg_count + extra_count + 4), sizeof *bake_argv);
        if (!bake_argv) {
            code = mb_cli_fail(CMD, MB_ERR_NOMEM, NULL);
        } else {
            int n = 0;
            bake_argv[n++] = "bake";
            for (int i = 0; i < arg_count; ++i)
                if (shard_arg_kept_by_merge(args[i]))
                    bake_argv[n++] = (char *)args[i];
            for (int i = 0; i < extra_count; ++i)
                bake_argv[n++] = (char *)extra[i];
            bake_argv[n++] = "--out";
            bake_argv[n++] = abs_out;
            code = mb_cmd_bake_from_parts(n, bake_argv, parts);
            free(bake_argv);
        }
    }
    mb_shard_parts_free(parts);
    free(paths);
    free(extra);
    return code == -1 ? 0 : code;
}
