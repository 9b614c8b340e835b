/* fuzz_util.h - scaffolding shared by the fuzz targets in fuzz/ (each fuzz_<name>.c defines
 * LLVMFuzzerTestOneInput). The same target source is linked two ways: with libFuzzer in the
 * clang fuzz build (-DMB_FUZZ=ON, scripts/fuzz.sh), and with fuzz/replay_main.c in the normal
 * build, where ctest replays the committed seeds and tests/regressions/<name>/ through it.
 *
 * A target checks the contract of what it drives, not only that it does not crash: a broken
 * promise aborts through MB_FUZZ_REQUIRE, which libFuzzer reports as a crash and the replay
 * test as a failure. */
#ifndef MB_FUZZ_UTIL_H
#define MB_FUZZ_UTIL_H

#include "maskbake.h"

#include <stddef.h>
#include <stdint.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* Prints "fuzz contract violated: <what>" with the source line to stderr and aborts. */
void mb_fuzz_fail(const char *file, int line, const char *what);
#define MB_FUZZ_REQUIRE(cond, what) ((cond) ? (void)0 : mb_fuzz_fail(__FILE__, __LINE__, (what)))

/* A private directory for the files a target writes, created on first use under $MB_FUZZ_TMP,
 * else /dev/shm (memory, so a write costs no disk I/O), else $TMPDIR or /tmp; removed with its
 * files at exit. Aborts when it cannot be created: a target without it cannot run. */
const char *mb_fuzz_dir(void);

/* Writes size bytes to "<mb_fuzz_dir()>/<name>" (created or truncated) and returns that path in
 * a static buffer valid until the next call. Aborts on a write error. */
const char *mb_fuzz_write(const char *name, const void *data, size_t size);

/* Checks the error contract every public call shares: the message is one non-empty line, and
 * when path is not NULL it names that file. */
void mb_fuzz_check_error(const mb_error *err, const char *path);

/* Writes the input as a mesh file "in.<ext>" and loads it with mb_mesh_load. For "gltf", the
 * bytes after the first NUL (JSON holds none) become "in.bin", the buffer URI the seeds use.
 * Checks: the result is MB_OK, MB_ERR_INPUT or (for inputs over 1 MiB) MB_ERR_NOMEM; an error
 * obeys mb_fuzz_check_error and leaves the mesh zeroed; a loaded mesh passes mb_mesh_validate
 * (with require_uvs exactly when it has UVs), has unit normals and colours in [0, 1]. With
 * MB_FUZZ_VERBOSE set in the environment, prints what loaded or the error (for the replays). */
int mb_fuzz_mesh_load(const uint8_t *data, size_t size, const char *ext);

#endif
