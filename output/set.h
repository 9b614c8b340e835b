/* output/set.h - an output set: the files one command writes into one folder, committed as one.
 *
 * Every file maskbake creates in a folder goes through an output set (begin, add, commit or
 * release): it is written into a private staging folder (DIR/.maskbake-PID-XXXXXX, mkdtemp, mode
 * 0700, so nothing can be planted there and writers that open files by path, OIIO and tinygltf,
 * are safe), then moved into place by the commit. Single files outside a folder's set (a log)
 * use mb_file_create_new / mb_temp_create (maskbake.h).
 *
 * The folder's record, DIR/.maskbake.owned, lists every file maskbake owns there: its set (a
 * group name such as "bake" or "part-2-of-4"), its XXH3-64 content hash, its size and its name.
 * A file is maskbake's to replace only while the record lists it with that very content: a file
 * a user edited (other bytes, whatever its mtime) or put there is theirs, and replacing it needs
 * force. A symbolic link or a directory is never owned.
 *
 * The commit, under an exclusive flock of DIR (so two commits into one folder take turns):
 *  1. an interrupted commit found in DIR is finished first (step 4 of it);
 *  2. every staged file is hashed and fsynced; each destination is checked against the record
 *     (an existing file the record does not own -> MB_ERR_OUTPUT, nothing moved, unless forced);
 *  3. the journal DIR/.maskbake.commit is written beside (temporary + fsync + rename + fsync of
 *     DIR): it names the staging folder, the files to move in order, the earlier files of the
 *     same group to remove, and the complete new record. Its rename is the commit point;
 *  4. the files are renamed into place in order, the group's stale files (those of its previous
 *     commit that this one does not write) removed while they still hold their recorded bytes,
 *     the record replaced (temporary + rename), the journal removed, the staging folder removed.
 * So after a kill at any instant DIR holds the whole previous set with its record (no journal
 * yet), or the whole new set with its record (journal gone), or a journal: an interrupted
 * commit, which mb_output_dir_recover (called first by every commit and by every reader of an
 * owned folder) finishes by redoing step 4, which is idempotent. A stale file is removed, not
 * kept: a narrower rebake leaves no map of an earlier one that compare or a golden check would
 * read. Files of other groups (a shard's parts beside a bake's outputs) are left as they are.
 */
#ifndef MB_OUTPUT_SET_H
#define MB_OUTPUT_SET_H

#include "maskbake.h"

#include <stdint.h>
#include <stdio.h>

/* The record's and the journal's names inside DIR. */
#define MB_OUTPUT_RECORD ".maskbake.owned"
#define MB_OUTPUT_JOURNAL ".maskbake.commit"

/* An output set being staged (opaque; mb_output_set_begin makes it, mb_output_set_release frees it). */
typedef struct mb_output_set mb_output_set;

/* Zero means defaults. */
typedef struct mb_output_set_options {
    const char *group; /* the set's name in the record, [A-Za-z0-9._-], NULL: "bake" */
    int force;         /* replace existing files the record does not own */
    int keep_stale;    /* keep the group's earlier files this set does not write (owned) instead of removing them */
} mb_output_set_options;

/* Per-file flag of mb_output_set_add: this file may replace one the record does not own (the
 * caller checked it is maskbake's by other means, or was told to). */
#define MB_OUTPUT_FILE_FORCE 1u

/* Starts a set of files for the existing folder dir: creates its staging folder inside dir and
 * holds a lock on it for the set's life. opts may be NULL. -> MB_ERR_OUTPUT naming dir. */
mb_result mb_output_set_begin(const char *dir, const mb_output_set_options *opts, mb_output_set **out,
                              mb_error *err);

/* The staging folder's path (inside dir), valid until mb_output_set_release. */
const char *mb_output_set_staging(const mb_output_set *s);

/* Adds the file name (a plain file name: no '/', no newline, not "." or "..", not a name of
 * the record or journal) to the set; *staged (may be NULL) gets the path inside the staging
 * folder to write it at, owned by the set. A name added but never written is not part of the
 * commit. Adding a name twice gives the same path. flags: MB_OUTPUT_FILE_FORCE or 0. */
mb_result mb_output_set_add(mb_output_set *s, const char *name, unsigned flags, const char **staged, mb_error *err);

/* mb_output_set_add, then the staged file created exclusively and opened for writing ("w"). */
FILE *mb_output_set_fopen(mb_output_set *s, const char *name, unsigned flags, mb_error *err);

/* Commits the set (steps 1-4 above). On an error before the commit point nothing in dir
 * changed; the staged files stay until release. A set commits once. */
mb_result mb_output_set_commit(mb_output_set *s, mb_error *err);

/* Removes the staging folder with whatever is left in it and frees s (NULL is ignored). A set
 * released without a commit leaves dir as it was. */
void mb_output_set_release(mb_output_set *s);

/* Finishes an interrupted commit in dir (a journal without its process), under the folder's
 * lock: MB_OK when there was none or it was finished, MB_ERR_OUTPUT when dir cannot be locked
 * or the journal cannot be finished (naming it). A missing dir is MB_OK. */
mb_result mb_output_dir_recover(const char *dir, mb_error *err);

/* Whether maskbake owns dir/name. */
typedef enum mb_output_owner {
    MB_OUTPUT_ABSENT,  /* nothing there (not even a dangling link) */
    MB_OUTPUT_OWNED,   /* a regular file the record lists with its size and content hash */
    MB_OUTPUT_CHANGED, /* the record lists it, but its bytes differ: a user changed it */
    MB_OUTPUT_FOREIGN  /* not listed, or a link, a directory, anything but a regular file */
} mb_output_owner;

/* Reads dir's record (after mb_output_dir_recover, which the caller runs first) and answers for
 * name; *group (may be NULL) gets the set it belongs to ("" unless owned or changed). */
mb_output_owner mb_output_dir_owner(const char *dir, const char *name, char group[64]);

/* The XXH3-64 hash and size of the regular file path, without following a final symbolic
 * link. -> MB_ERR_OUTPUT when it cannot be read. */
mb_result mb_output_file_hash(const char *path, uint64_t *hash, uint64_t *size, mb_error *err);

#endif
