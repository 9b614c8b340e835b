/* file_digest.h - the XXH3-64 of a file's bytes, and a run's record of the hashes already taken.
 * Listing a sculpt's references (mesh/references.h) reads its OBJ whole for the mtllib lines;
 * the bake's identity then takes that file's hash from the record instead of reading hundreds
 * of MB a second time. */
#ifndef MB_CORE_FILE_DIGEST_H
#define MB_CORE_FILE_DIGEST_H

#include "maskbake.h"

#include <stddef.h>
#include <stdint.h>
#include <sys/stat.h>
#include <xxhash.h>

/* One file as it was when read whole: its identity (device, inode, size, modification time),
 * the XXH3-64 of its bytes and, when a scan read it for the files it names
 * (mesh/references.c), those names: names_size bytes of NUL-terminated strings. */
typedef struct mb_file_digest {
    dev_t device;
    ino_t inode;
    off_t size;
    struct timespec modified;
    uint64_t hash;
    char *names;
    size_t names_size;
    int has_names; /* names were recorded (none found is names_size 0) */
} mb_file_digest;

/* The hashes a run has taken; zero-initialised is empty, the caller frees it. */
typedef struct mb_file_digests {
    mb_file_digest *items;
    size_t count, capacity;
} mb_file_digests;

/* Records hash for the file whose fstat before the read was *st (d may be NULL: nothing is
 * recorded), with the names a scan found in it when names is not NULL (copied). Out of memory,
 * nothing is recorded and the file is simply read again if asked. */
void mb_file_digests_add(mb_file_digests *d, const struct stat *st, uint64_t hash, const char *names,
                         size_t names_size);

/* The record of the file *st describes, unchanged, or NULL (d may be NULL). */
const mb_file_digest *mb_file_digests_find(const mb_file_digests *d, const struct stat *st);

/* The XXH3-64 of path's bytes into *hash: from d (may be NULL) when it holds the same file
 * unchanged, else read through and recorded in d. A folder (a part folder of meshes) hashes the
 * names of its entries, not their contents: whoever reads it lists its files (mesh/references.h)
 * and hashes them. MB_ERR_INPUT naming the file when it is not a regular file or folder or cannot
 * be read (a FIFO is refused unopened: opening it would block). */
mb_result mb_file_hash(const char *path, mb_file_digests *d, uint64_t *hash, mb_error *err);

void mb_file_digests_free(mb_file_digests *d);

#endif
