/* shard.h - partial results of `maskbake bake --shard K/N` and their assembly by `maskbake
 * merge` (cli/shard.c).
 *
 * A part is two files in the bake's DIR: part-K-of-N.exr, one float channel per baked signal
 * (named as mb_signal_name), "coverage", "miss", "valid.G" per padding validity group and, with
 * adaptive AO, "ao_rays" and "ao_error", all unpadded; and part-K-of-N.json: the shard, the
 * options hash, the bake's arguments and working directory (what merge re-reads to write the
 * outputs exactly as bake would), the mesh bounds, the validity groups, every count, the
 * bake's identity (cli/stamp.h) and the XXH3-64 of the image.
 */
#ifndef MB_CLI_SHARD_H
#define MB_CLI_SHARD_H

#include "cli/bake_args.h"
#include "maskbake/output.h"

#include <jansson.h>

/* Stages the part of a sharded bake in set (its two files, committed together with the set
 * into out_dir), recording identity (the bake's stamp, may be NULL). argv are the bake's own
 * (argv[0] the subcommand); lo/hi the low and high poly's bounds. */
mb_result shard_write_part(const char *out_dir, const json_t *identity, int argc, char **argv,
                           const mb_bake_result *res, const double lo[2][3], const double hi[2][3], mb_output_set *set,
                           mb_error *err);

/* The parts of one sharded bake, checked to agree. */
typedef struct shard_parts {
    int count;                   /* N */
    json_t **docs;               /* docs[K - 1]: the part's JSON */
    char **exr;                  /* exr[K - 1]: its image */
    double lo[2][3], hi[2][3];   /* the meshes' bounds (the miss check's message) */
    mb_identity identity;        /* the identity every part was baked under */
} shard_parts;

/* Reads the JSON of every part (paths name the .json or the .exr of a part, or a folder: every
 * part-K-of-N.json in it) and checks they belong together: the same options hash, N and
 * identity (maskbake/output.h: the same bytes read, settings and build), every K from 1 to N
 * exactly once, each image the one its JSON names (its XXH3-64). MB_ERR_INPUT naming the part,
 * and for other identities the file that differs. */
mb_result shard_parts_open(char *const *paths, int count, shard_parts *parts, mb_error *err);

/* Whether the inputs on disk are still those the shards read: stamp is the identity merge took
 * of them (mb_stamp_of_bake). MB_ERR_INPUT naming the file that changed. */
mb_result shard_parts_check_inputs(const shard_parts *parts, const json_t *stamp, mb_error *err);

/* The arguments the parts were baked with and the directory they ran in (owned by parts). */
int shard_parts_args(const shard_parts *parts, const char ***args, const char **cwd);

/* Assembles the parts' planes into *res (zeroed first), sums their counts into res->stats and
 * pads the planes with the same code as an unsharded bake. */
mb_result shard_parts_merge(const shard_parts *parts, mb_progress_fn progress, void *user, mb_bake_result *res,
                            mb_error *err);

void shard_parts_free(shard_parts *parts);

/* `maskbake bake` with argv whose bake is the merge of parts (cli/cmd_bake.c): the outputs,
 * report and checks of an unsharded bake, the high poly never read. */
int mb_cmd_bake_from_parts(int argc, char **argv, const shard_parts *parts);

#endif
