/* files.h - the temporary files and renames underneath maskbake's exclusive, atomic writes
 * (core/files.c); the public pieces are mb_file_create_new and mb_file_write_atomic (maskbake.h)
 * and output sets (maskbake/output.h).
 *
 * mb_temp_create: creates a new temporary file beside final_path for an atomic write,
 * "<dir>/.<name>.tmp-<pid>-<6 random>", with O_CREAT|O_EXCL|O_NOFOLLOW (mode 0666 less the
 * umask), and returns its descriptor (-1 with err set on failure); its name goes into tmp.
 * Write it, close it, then mb_commit_file(tmp, final_path) or remove(tmp).
 */
#ifndef MB_CORE_FILES_H
#define MB_CORE_FILES_H

#include "maskbake.h"

#include <stddef.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

int mb_temp_create(const char *final_path, char *tmp, size_t tmp_size, mb_error *err);

/* mb_temp_create as a stdio stream opened for writing ("w"); NULL with err set on failure. */
FILE *mb_temp_fopen(const char *final_path, char *tmp, size_t tmp_size, mb_error *err);

/* Creates a private folder (mode 0700, mkdtemp) beside near_path, "<dir>/.maskbake-<pid>-XXXXXX",
 * into dir: for writers that open files by path themselves (tinygltf, OpenMesh), which write
 * there, where nothing can be planted, and rename the result into place. */
mb_result mb_private_dir_create(const char *near_path, char *dir, size_t dir_size, mb_error *err);

/* Renames tmp_path onto final_path (atomic on one filesystem; a symbolic link at final_path is
 * replaced, never followed); on failure removes tmp_path. */
mb_result mb_commit_file(const char *tmp_path, const char *final_path, mb_error *err);

#ifdef __cplusplus
}
#endif

#endif
