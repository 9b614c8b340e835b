/* mesh_format.h - which file format a mesh path names (internal to mesh/). One place decides,
 * so the loader's dispatch and the OpenMesh shim's format-specific checks always agree. */
#ifndef MB_MESH_FORMAT_H
#define MB_MESH_FORMAT_H

#include "maskbake.h"

#include <sys/stat.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum mb_mesh_format {
    MB_MESH_FORMAT_UNKNOWN = 0,
    MB_MESH_FORMAT_OBJ,
    MB_MESH_FORMAT_PLY,
    MB_MESH_FORMAT_OFF,
    MB_MESH_FORMAT_STL,
    MB_MESH_FORMAT_GLTF,
    MB_MESH_FORMAT_GLB
} mb_mesh_format;

/* Format from the path's extension, compared case-insensitively ("MESH.OBJ" is OBJ). */
mb_mesh_format mb_mesh_format_from_path(const char *path);

/* Why a file with this status cannot be read as mesh data: "is a FIFO (named pipe)", "is a
 * socket", "is a device", "is empty (0 bytes)"; NULL for a regular file with data and for a
 * directory (a part folder, mb_mesh_load_folder). Callers take the status before opening (stat)
 * or from a descriptor opened with O_NONBLOCK, so that a FIFO can never block a load. */
const char *mb_file_status_problem(const struct stat *st);

/* The mesh files of a part folder, as full paths in byte order of their names (*paths and its
 * strings owned by the caller: mb_mesh_folder_files_free). Names starting with '.' are passed
 * over (".", "..", hidden files); any other entry must be a regular mesh file (by extension):
 * a symbolic link (maskbake never follows a link it did not make), a folder, a FIFO or a file of
 * another kind is MB_ERR_INPUT naming it, and so is a folder without mesh files. */
mb_result mb_mesh_folder_files(const char *dir, char ***paths, size_t *count, mb_error *err);

void mb_mesh_folder_files_free(char **paths, size_t count);

/* A part folder (mb_mesh_folder_files) as one mesh: every file loaded by mb_mesh_load with opts
 * and appended in order (vertices, triangles, UV sets, textures). Each triangle's part is its
 * file's part name, or, where the file names none (no OBJ o/g, no glTF node or mesh name; PLY,
 * OFF, STL), the file's name without its extension; parts and materials of one name across files
 * are one. Where some files have normals and others none, those get their smooth normals; where
 * some are read flat-shaded (opts->flat_shading) and others not, all are read smooth. */
mb_result mb_mesh_load_folder(const char *dir, const mb_load_options *opts, mb_mesh *out, mb_error *err);

/* Says one warning (printf-style, one line naming the file) through opts->warning; nothing
 * when opts or its callback is NULL. A message longer than mb_error's is truncated. */
void mb_load_warn(const mb_load_options *opts, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

#ifdef __cplusplus
}
#endif

#endif
