/* output_guard.h - decides, before anything is written, whether a command's outputs may replace
 * what is on disk (CLI only).
 *
 * Two rules, checked for every output path:
 * 1. Never over an input, nor over a file an input references (mesh/references.h): a glTF's
 *    buffers[].uri and images[].uri (relative, percent-decoded; data: and other scheme URIs
 *    skipped), a GLB's JSON chunk's external URIs, an OBJ's `mtllib` files and the texture maps inside them
 *    (map_*, bump, disp, decal, refl, norm), a PLY's `comment TextureFile` names. Paths are
 *    compared after realpath (symlinks followed); a path that does not exist yet is compared
 *    as the place it would be created (its deepest existing ancestor resolved, the rest
 *    appended), so a missing referenced texture is protected too. -> MB_ERR_USAGE (exit 2).
 * 2. An existing file is replaced only if maskbake owns it: the folder's record of its output
 *    sets (DIR/.maskbake.owned, output/set.h) lists it with its very bytes (a file a user
 *    edited, whatever its mtime, or put there is theirs). A folder without a record, baked by
 *    an older maskbake, is judged by its report.json: a maskbake report (a "version" string
 *    and an "outputs" array) that lists a file of that name, the file not newer than it. An
 *    interrupted commit in the folder is finished first. Otherwise the caller's force flag is
 *    needed. -> MB_ERR_OUTPUT (exit 4), as `maskbake pack` does for an existing output.
 * An input that cannot be parsed well enough to list its references (a .gltf that is not
 * JSON, a truncated .glb) is MB_ERR_INPUT: its references are unknown, so nothing is safe.
 */
#ifndef MB_CLI_OUTPUT_GUARD_H
#define MB_CLI_OUTPUT_GUARD_H

#include "core/file_digest.h"
#include "maskbake.h"

#include <stddef.h>

/* Checks outputs[0..output_count) against inputs[0..input_count) (NULL entries are skipped)
 * with the two rules above; force lifts rule 2 only. Reads files, writes nothing. The error
 * is one line naming the output and the input (or referencing input) it collides with. Each
 * file it reads to the end (an OBJ, an MTL) is hashed into digests when they are given (may
 * be NULL), so a stamp taken next need not read it again. */
mb_result mb_output_guard_check(const char *const *inputs, size_t input_count,
                                const char *const *outputs, size_t output_count, int force,
                                mb_file_digests *digests, mb_error *err);

/* Rule 2 alone, for outputs whose force differs from file to file (so rule 1 can read the
 * inputs once for all of them): the first existing output a previous bake did not write, and
 * how many there are. -> MB_ERR_OUTPUT. */
mb_result mb_output_guard_replacements(const char *const *outputs, size_t count, mb_error *err);

/* Resolves path to an absolute, symlink-free path: realpath when it exists, else the resolved
 * parent plus the last component ("." and ".." applied lexically), so a path not yet created
 * resolves to where it would be. Returns 0 when the result does not fit in PATH_MAX or the
 * working directory itself cannot be resolved. */
int mb_path_resolve(const char *path, char *out);

/* ---------------------------------------------------------------- staged files
 * Files a command writes outside a bake's output set (maskbake preview's sheet, maskbake
 * report's page and sheet, a batch's summary, index.html and JUnit file) are staged each in the
 * output set of its folder (output/set.h) and committed together, so that folder's record lists
 * them with their bytes: a later bake, --skip-unchanged or ownership check sees the files as
 * they are. The sets keep their group's other files (a redrawn sheet removes nothing). */
typedef struct mb_output_stage mb_output_stage;

/* Whether the existing file path may be replaced by a staged write: yes when nothing is there,
 * with force, when its folder's record owns it (its very bytes), or when allowed (the caller
 * knows it is maskbake's another way: a tag, an older maskbake's file in a folder without a
 * record). Else MB_ERR_OUTPUT (exit 4) naming it. An interrupted commit there is finished first. */
mb_result mb_output_guard_may_replace(const char *path, int allowed, int force, mb_error *err);

/* A new, empty stage (NULL without memory). Its sets are named group ([A-Za-z0-9._-]), except
 * in a folder whose record lists the file follow (may be NULL): there they join follow's set,
 * so a sheet drawn for a bake's report.json is of that bake's set, and a rebake that no longer
 * writes it removes it as it removes its other stale files. force: as --force. */
mb_output_stage *mb_output_stage_new(const char *group, const char *follow, int force);

/* Stages path (in the set of its folder, begun on first use) after mb_output_guard_may_replace
 * allowed it; *staged gets the path to write it at, valid until mb_output_stage_free. */
mb_result mb_output_stage_add(mb_output_stage *st, const char *path, int allowed, const char **staged, mb_error *err);

/* Commits every set of the stage, in the order they were begun (the first error stops). */
mb_result mb_output_stage_commit(mb_output_stage *st, mb_error *err);

/* Removes what is left staged and frees st (NULL is ignored). */
void mb_output_stage_free(mb_output_stage *st);

#endif
