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

/* Why a file with this status cannot be read as mesh data: "is a directory", "is a FIFO (named
 * pipe)", "is a socket", "is a device", "is empty (0 bytes)"; NULL for a regular file with
 * data. Callers take the status before opening (stat) or from a descriptor opened with
 * O_NONBLOCK, so that a FIFO can never block a load. */
const char *mb_file_status_problem(const struct stat *st);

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
