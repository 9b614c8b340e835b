/* shard_args.h - what a shard's part records of the command line and what merge takes back
 * (cli/shard_args.c), for the library's parts (maskbake/shard.h): merge parses the recorded
 * arguments again with the same option table, so its outputs come out of the same code as an
 * unsharded bake's. */
#ifndef MB_CLI_SHARD_ARGS_H
#define MB_CLI_SHARD_ARGS_H

#include <stddef.h>

/* A part's arguments and the options hash's key of them. */
typedef struct shard_args {
    const char **args;  /* argv[1..argc) without --shard and --out and their values (borrowed) */
    int count;
    char *key;          /* each recorded argument but --quiet, --threads and --progress (which
                           change no bit) and their values, NUL-terminated, one after another */
    size_t key_size;
} shard_args;

/* Fills *out from a bake's argv (argv[0] the subcommand; out borrows its strings). Returns 0,
 * or -1 out of memory (out then empty). Release with shard_args_free. */
int shard_args_make(int argc, char **argv, shard_args *out);

void shard_args_free(shard_args *s);

/* 0 for a recorded argument merge leaves out: what the shards were allowed (--force) or asked to
 * skip (--skip-unchanged) is none of merge's (it has its own --force, and its outputs are never
 * skipped); else 1. */
int shard_arg_kept_by_merge(const char *arg);

#endif
