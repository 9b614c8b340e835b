/* stamp.h - the stamp of a bake job's outputs (DIR/stamp.json), for incremental batches: the
 * bake's identity (maskbake/output.h: every byte the bake reads, its settings and the build of
 * maskbake) as JSON. A rerun whose stamp matches, with every recorded output present, is
 * skipped. A shard's part records the same object, which merge checks. The stamp's JSON, its
 * file and its check are the library's (maskbake/output.h); here are a job's settings and its
 * stamp from them. */
#ifndef MB_CLI_STAMP_H
#define MB_CLI_STAMP_H

#include "cli/bake_args.h"
#include "maskbake/output.h"

#include <stdint.h>

/* The canonical text of a bake's settings for its stamp (the caller frees it): the job object
 * with sorted keys ("" without one), then each flag of argv[1..argc) in order except those that
 * do not change results (--job and its file, which the object stands for, --threads,
 * --progress, --quiet, --force, --skip-unchanged) or say where a result goes (--out, --shard).
 * A batch job and a `maskbake bake --job` of the same file so get the same text, and the
 * shards of a bake and their merge the text of the unsharded bake. */
char *mb_stamp_settings(const json_t *job, int argc, char **argv);

/* Computes the stamp of the settings in *a: the identity of its meshes (and the files they
 * reference), every image its channel sources read, settings (the canonical text of the job's
 * settings, which the caller builds) and build (0: this build's, mb_identity_build), each file's
 * hash taken from digests when they hold it (may be NULL; new hashes are recorded there), as a
 * JSON object the caller owns (mb_stamp_identity_json). NULL with *result and err set when an
 * input cannot be read. */
json_t *mb_stamp_compute(const bake_args *a, const char *settings, mb_file_digests *digests, uint64_t build,
                         mb_result *result, mb_error *err);

/* The canonical settings of a `maskbake bake` run (the caller frees them): its job file's object
 * and its flags (mb_stamp_settings). NULL with *result and err set when the job file cannot be
 * read. */
char *mb_stamp_settings_of_bake(const bake_args *a, mb_result *result, mb_error *err);

/* The stamp of a `maskbake bake` run: its job file's object and its flags (mb_stamp_settings)
 * over its inputs (digests as for mb_stamp_compute). NULL with *result and err set when the job
 * file or an input cannot be read. */
json_t *mb_stamp_of_bake(const bake_args *a, mb_file_digests *digests, mb_result *result, mb_error *err);

#endif
