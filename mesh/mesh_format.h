/* mesh_format.h - which file a path's status lets a loader read (internal to mesh/). Which
 * format a path names is public (mb_mesh_format_from_path, maskbake.h): one place decides, so
 * the loader's dispatch and the OpenMesh shim's format-specific checks always agree. */
#ifndef MB_MESH_FORMAT_H
#define MB_MESH_FORMAT_H

#include "maskbake.h"

#include <sys/stat.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Why a file with this status cannot be read as mesh data: "is a directory", "is a FIFO (named
 * pipe)", "is a socket", "is a device", "is empty (0 bytes)"; NULL for a regular file with
 * data. Callers take the status before opening (stat) or from a descriptor opened with
 * O_NONBLOCK, so that a FIFO can never block a load. */
const char *mb_file_status_problem(const struct stat *st);

#ifdef __cplusplus
}
#endif

#endif
