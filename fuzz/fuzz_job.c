/* fuzz_job.c - the job file of `maskbake bake --job` (cli/job.c over the option table of
 * cli/bake_args.c): the input is written as job.json next to a small valid low poly (low.obj)
 * and parsed as `maskbake bake --job job.json --out out`. Checks the parser's contract: it
 * returns 0 (settings ready), 2 (usage) or 3 (a bad job file or input), never anything else,
 * and a successful parse is released without leaks (ASan in the fuzz build, and in the
 * sanitizer run of the replays). Errors go to stderr as the command prints them. */
#define _POSIX_C_SOURCE 200809L
#include "fuzz/fuzz_util.h"

#include "cli/bake_args.h"

#include <stdio.h>
#include <string.h>

static const char low_obj[] = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n";

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static int have_low;
    if (!have_low) {
        mb_fuzz_write("low.obj", low_obj, sizeof low_obj - 1);
        have_low = 1;
    }
    char job[4096];
    snprintf(job, sizeof job, "%s", mb_fuzz_write("job.json", data, size));
    char out[4096];
    snprintf(out, sizeof out, "%s/out", mb_fuzz_dir());
    char *argv[] = {"bake", "--job", job, "--out", out, "--quiet", NULL};
    bake_args a;
    int code = bake_args_parse(6, argv, BAKE_CMD_BAKE, &a);
    MB_FUZZ_REQUIRE(code == 0 || code == 2 || code == 3, "bake_args_parse returned another exit code");
    if (code == 0)
        bake_args_free(&a);
    return 0;
}
