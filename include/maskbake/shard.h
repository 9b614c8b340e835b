/* maskbake/shard.h - the parts of a sharded bake (mb_bake_options.shard_index / shard_count),
 * written by each shard and merged into the whole (job/shard.c): what `maskbake bake --shard
 * K/N` writes and `maskbake merge` reads. Conventions as in maskbake.h.
 *
 * A part is two files: part-K-of-N.exr, one float channel per baked signal (named as
 * mb_signal_name), "coverage", "miss", "valid.G" per padding validity group and, with adaptive
 * AO, "ao_rays" and "ao_error", all unpadded; and part-K-of-N.json: the shard, the options hash,
 * the caller's arguments (strings the library only records and gives back: a front end's own
 * settings, which its merge reads again to write the outputs as the whole bake would) and the
 * working directory, the mesh bounds, the validity groups, every count, the bake's identity
 * (maskbake/output.h) and the XXH3-64 of the image. The options hash covers the caller's
 * settings key and the resolved settings, so parts of different bakes are refused together.
 */
#ifndef MASKBAKE_SHARD_H
#define MASKBAKE_SHARD_H

#include "maskbake.h"
#include "maskbake/job.h"
#include "maskbake/output.h"

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

struct json_t; /* jansson's json_t */

/* What a part records beside the planes. Every pointer is borrowed for the call. */
typedef struct mb_shard_part_options {
    const char *out_dir;               /* the bake's folder, as messages name it */
    const char *const *args;           /* recorded as given, arg_count of them (may be NULL): what
                                          mb_shard_parts_args gives back */
    int arg_count;
    const void *settings_key;          /* bytes the options hash covers (may be NULL): what sets
                                          this bake's settings apart besides the resolved ones */
    size_t settings_key_size;
    const struct json_t *identity;     /* the bake's stamp (mb_stamp_identity_json), checked by
                                          the merge; required */
} mb_shard_part_options;

/* Stages the part of shard res->stats.shard_index of shard_count in set (its two files, committed
 * with the set), from a bake with shard_count > 0; lo/hi are the low and high polys' boxes. What
 * an mb_job_part_writer's write calls, with the arguments it is given. MB_ERR_OUTPUT naming the
 * file when one cannot be written (or opts->identity is NULL). */
mb_result mb_shard_write_part(const mb_shard_part_options *opts, const mb_bake_result *res,
                              const double lo[2][3], const double hi[2][3], mb_output_set *set,
                              mb_error *err);

/* The parts of one sharded bake, read and checked to agree (opaque). */
typedef struct mb_shard_parts mb_shard_parts;

/* Reads the JSON of every part (paths name the .json or the .exr of a part, or a folder: every
 * part-K-of-N.json in it) and checks they belong together: the same options hash, N and
 * identity (the same bytes read, settings and build), every K from 1 to N exactly once, each
 * image the one its JSON names (its XXH3-64). *parts is NULL on failure, else freed with
 * mb_shard_parts_free. MB_ERR_INPUT naming the part, and for other identities the file that
 * differs; MB_ERR_NOMEM. */
mb_result mb_shard_parts_open(const char *const *paths, int count, mb_shard_parts **parts, mb_error *err);

/* Whether the inputs on disk are still those the shards read: identity is the stamp taken of
 * them now (mb_stamp_identity_json). MB_ERR_INPUT naming the file that changed. */
mb_result mb_shard_parts_check_inputs(const mb_shard_parts *parts, const struct json_t *identity,
                                      mb_error *err);

/* The arguments the first part recorded (mb_shard_part_options.args), *count of them, and in
 * *cwd (may be NULL) the working directory it was baked in ("" when unknown). Owned by parts. */
const char *const *mb_shard_parts_args(const mb_shard_parts *parts, int *count, const char **cwd);

/* Assembles the parts' planes into *res (zeroed first), sums their counts into res->stats and
 * pads the planes as an unsharded bake does (mb_bake_pad, with progress). MB_ERR_INPUT naming a
 * part whose image or counts do not fit; *res is empty on failure. */
mb_result mb_shard_parts_merge(const mb_shard_parts *parts, mb_progress_fn progress, void *progress_user,
                               mb_bake_result *res, mb_error *err);

/* The parts as a job's stand-in for the bake (mb_job_options.parts): check and merge are the two
 * calls above, lo/hi the boxes the parts recorded. parts must outlive the run. */
void mb_shard_parts_job(const mb_shard_parts *parts, mb_job_parts *out);

/* Releases parts (NULL is fine). */
void mb_shard_parts_free(mb_shard_parts *parts);

#ifdef __cplusplus
}
#endif

#endif /* MASKBAKE_SHARD_H */
