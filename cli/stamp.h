/* stamp.h - the stamp of a bake job's outputs (DIR/stamp.json), for incremental batches: the
 * bake's identity (maskbake/output.h: every byte the bake reads, its settings and the build of
 * maskbake) as JSON. A rerun whose stamp matches, with every recorded output present, is
 * skipped. A shard's part records the same object, which merge checks. */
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

/* The stamp of a `maskbake bake` run: its job file's object and its flags (mb_stamp_settings)
 * over its inputs (digests as for mb_stamp_compute). NULL with *result and err set when the job
 * file or an input cannot be read. */
json_t *mb_stamp_of_bake(const bake_args *a, mb_file_digests *digests, mb_result *result, mb_error *err);

/* An identity as JSON: {"hash": "xxh3-64", "maskbake": version, "build", "settings",
 * "inputs": {path: xxh3}, "files": [{"path", "role", "referenced", "xxh3"}], "stamp": the
 * identity}, hashes as 16 hex digits, "absent" for a referenced file that is not there. */
json_t *mb_stamp_identity_json(const mb_identity *id);

/* Reads such an object back into *id (the caller frees it), checking that its parts make its
 * stamp. MB_ERR_INPUT saying what is malformed (the caller names the file). */
mb_result mb_stamp_identity_read(const json_t *o, mb_identity *id, mb_error *err);

/* *matches: 1 when DIR/stamp.json holds the same "stamp" as stamp and every output that
 * DIR/report.json lists exists (as a file of DIR, whatever working directory wrote it) and,
 * where DIR has a record of its output sets (maskbake/output.h), holds the bytes it was committed
 * with; else 0 (no stamp, another one). An interrupted commit in DIR is finished first. A
 * stamp.json or report.json there that does not parse (nested past jansson's limit, malformed)
 * is MB_ERR_INPUT naming it, *matches 0. */
mb_result mb_stamp_matches(const char *dir, const json_t *stamp, int *matches, mb_error *err);

/* Writes stamp to the new file path (created exclusively: a bake writes it into its output
 * set, cli/cmd_bake.c, which commits it with the outputs). */
mb_result mb_stamp_write_file(const char *path, const json_t *stamp, mb_error *err);

#endif
