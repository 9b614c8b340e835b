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

#endif
