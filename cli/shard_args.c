/* shard_args.c - a shard's recorded arguments and merge's reading of them (cli/shard_args.h). */
#include "cli/shard_args.h"

#include <stdlib.h>
#include <string.h>

/* Whether arg is the flag name, alone or as name=value. */
static int arg_is(const char *arg, const char *name)
{
    size_t n = strlen(name);
    return !strncmp(arg, name, n) && (arg[n] == 0 || arg[n] == '=');
}

int shard_args_make(int argc, char **argv, shard_args *out)
{
    memset(out, 0, sizeof *out);
    out->args = calloc((size_t)(argc > 0 ? argc : 1), sizeof *out->args);
    size_t size = 1;
    for (int i = 1; i < argc; ++i)
        size += strlen(argv[i]) + 1;
    out->key = malloc(size);
    if (!out->args || !out->key) {
        shard_args_free(out);
        return -1;
    }
    for (int i = 1; i < argc; ++i) {
        if (arg_is(argv[i], "--shard") || arg_is(argv[i], "--out")) {
            i += strchr(argv[i], '=') == NULL; /* and its value */
            continue;
        }
        out->args[out->count++] = argv[i];
    }
    for (int i = 0; i < out->count; ++i) {
        const char *arg = out->args[i];
        if (arg_is(arg, "--quiet"))
            continue;
        if (arg_is(arg, "--threads") || arg_is(arg, "--progress")) {
            i += strchr(arg, '=') == NULL; /* and its value */
            continue;
        }
        const size_t n = strlen(arg) + 1;
        memcpy(out->key + out->key_size, arg, n);
        out->key_size += n;
    }
    return 0;
}

void shard_args_free(shard_args *s)
{
    free(s->args);
    free(s->key);
    memset(s, 0, sizeof *s);
}

int shard_arg_kept_by_merge(const char *arg)
{
    return !arg_is(arg, "--force") && !arg_is(arg, "--skip-unchanged");
}
