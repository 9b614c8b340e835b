/* maskbake/output.h - libmaskbake's output stage: what a bake reads (its identity), the sets
 * of files a command writes into a folder and commits as one, and the guard that decides what
 * may be replaced. Conventions as in maskbake.h (mb_result, mb_error, the caller owns memory).
 */
#ifndef MASKBAKE_OUTPUT_H
#define MASKBAKE_OUTPUT_H

#include "maskbake.h"

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------- the files a run has read (core/file_digest.c)
 *
 * The XXH3-64 hashes a run has taken of the files it read whole, so a later step (the output
 * guard's listing of an OBJ's references, then the identity) need not read hundreds of MB a
 * second time. Zero-initialised is empty; pass one record to every call of a run, or NULL. */
typedef struct mb_file_digest mb_file_digest; /* one file's entry (opaque) */
typedef struct mb_file_digests {
    mb_file_digest *items;
    size_t count, capacity;
} mb_file_digests;

/* The XXH3-64 of path's bytes into *hash: from d (may be NULL) when it holds the same file
 * unchanged, else read through and recorded in d. A folder (a part folder of meshes) hashes the
 * names of its entries, not their contents: whoever reads it lists its files (mesh/references.h)
 * and hashes them. MB_ERR_INPUT naming the file when it is not a regular file or folder or cannot
 * be read (a FIFO is refused unopened: opening it would block). */
mb_result mb_file_hash(const char *path, mb_file_digests *d, uint64_t *hash, mb_error *err);

/* Releases the record's entries and zeroes it. Safe on a zeroed record. */
void mb_file_digests_free(mb_file_digests *d);

/* ---------------------------------------------------------------- the bake's identity (output/identity.c)
 *
 * The identity of a bake: one XXH3-64 of every byte the bake reads, of its
 * settings and of the build of maskbake that bakes. Two bakes with the same identity write the
 * same bits, so a stamp (a folder's outputs are up to date), a batch's cache, the parts of a
 * sharded bake and their merge all compare identities, computed here and nowhere else.
 *
 * What it covers, in this order: the low poly, the high poly and the cage (each with every
 * file it references, mesh/references.h: glTF buffers and images, GLB external URIs, an OBJ's
 * .mtl files and their maps, a PLY's texture), then every image a channel source reads; the
 * settings' canonical text (the caller's: a job object and flags); the build (version and the
 * XXH3-64 of the binary holding this code and of the image module, so a rebuilt baker never
 * reuses an old result). A
 * referenced file that is not there counts as absent, so creating it changes the identity. The
 * paths themselves do not count: the same job run from another folder has the same identity.
 */

/* What a bake reads a file as. */
typedef enum mb_identity_role {
    MB_IDENTITY_LOW = 0,
    MB_IDENTITY_HIGH,
    MB_IDENTITY_CAGE,
    MB_IDENTITY_IMAGE, /* an image a channel source reads */
    MB_IDENTITY_ROLE_COUNT
} mb_identity_role;

/* What to identify. Zero-initialised: no inputs, no settings, this build. */
typedef struct mb_identity_options {
    const char *low, *high, *cage;     /* mesh files; NULL: not read by the bake */
    const char *const *images;         /* image_count images channel sources read (NULL entries skipped) */
    size_t image_count;
    const char *settings;              /* the settings' canonical text; NULL: "" */
    uint64_t build;                    /* the build's hash (mb_identity_build); 0: computed here */
    mb_file_digests *digests;          /* hashes (and reference lists) this run already took, and
                                          where the new ones go; NULL: every file is read */
} mb_identity_options;

/* One file of the identity. */
typedef struct mb_identity_file {
    char *path;            /* as the bake opens it (a reference joined to its mesh's folder) */
    mb_identity_role role; /* the input it belongs to */
    int referenced;        /* 0: the input itself; 1: a file the input references */
    int present;           /* 0: a referenced file that is absent or not a readable regular file */
    uint64_t hash;         /* XXH3-64 of its bytes; 0 when absent */
} mb_identity_file;

/* A computed identity; mb_identity_free releases it. */
typedef struct mb_identity {
    uint64_t hash;     /* the identity */
    uint64_t settings; /* XXH3-64 of the settings' text */
    uint64_t build;    /* the build's hash */
    mb_identity_file *files;
    size_t file_count;
} mb_identity;

/* The build's hash: MB_VERSION_STRING, the XXH3-64 of what runs of the file holding
 * libmaskbake's code (found with dladdr: the shared library, or the executable it is linked
 * into) and of the OpenImageIO module images would be written with (pack/image_module.h), when
 * there is one: an ELF file's program headers and loaded segments (its debug sections left
 * out), anything else whole.
 * MB_ERR_INPUT naming the file when it cannot be read. A batch computes it once for all its
 * jobs. */
mb_result mb_identity_build(mb_file_digests *digests, uint64_t *build, mb_error *err);

/* Computes the identity of what o describes into *out (the caller frees it). An input that is
 * not a readable regular file, or a glTF whose references cannot be listed, is MB_ERR_INPUT
 * naming it; MB_ERR_NOMEM. */
mb_result mb_identity_compute(const mb_identity_options *o, mb_identity *out, mb_error *err);

/* The role's name: "low", "high", "cage", "image". */
const char *mb_identity_role_name(mb_identity_role role);

/* Whether was and now differ, and if so one line saying what first differs into why (NULL:
 * not said): a file ("high ../high.obj differs"), one added or gone, the settings or the build.
 * Returns 0 when the identities are equal. */
int mb_identity_difference(const mb_identity *was, const mb_identity *now, char *why, size_t why_size);

/* The combined hash of id's parts, as mb_identity_compute sets id->hash: for an identity read
 * back from a record, to check that its parts and its hash agree. */
uint64_t mb_identity_combine(const mb_identity *id);

void mb_identity_free(mb_identity *id);

/* ---------------------------------------------------------------- stamps (output/stamp.c)
 *
 * The stamp of a folder's outputs (DIR/stamp.json, for incremental bakes and batches) and of a
 * shard's part is an identity as JSON, through jansson (struct json_t is jansson's json_t). */
struct json_t;

/* An identity as JSON: {"hash": "xxh3-64", "maskbake": version, "build", "settings",
 * "inputs": {path: xxh3}, "files": [{"path", "role", "referenced", "xxh3"}], "stamp": the
 * identity}, hashes as 16 hex digits, "absent" for a referenced file that is not there. */
struct json_t *mb_stamp_identity_json(const mb_identity *id);

/* Reads such an object back into *id (the caller frees it), checking that its parts make its
 * stamp. MB_ERR_INPUT saying what is malformed (the caller names the file). */
mb_result mb_stamp_identity_read(const struct json_t *o, mb_identity *id, mb_error *err);

/* *matches: 1 when DIR/stamp.json holds the same "stamp" as stamp and every output that
 * DIR/report.json lists exists (as a file of DIR, whatever working directory wrote it) and,
 * where DIR has a record of its output sets (below), holds the bytes it was committed with; else 0 (no stamp, another one). An interrupted commit in DIR is finished first. A
 * stamp.json or report.json there that does not parse (nested past jansson's limit, malformed)
 * is MB_ERR_INPUT naming it, *matches 0. */
mb_result mb_stamp_matches(const char *dir, const struct json_t *stamp, int *matches, mb_error *err);

/* Writes stamp to the new file path (created exclusively: a bake writes it into its output
 * set, which commits it with the outputs). */
mb_result mb_stamp_write_file(const char *path, const struct json_t *stamp, mb_error *err);

/* ---------------------------------------------------------------- output sets (output/set.c)
 *
 * An output set: the files one command writes into one folder, committed as one.
 *
 * Every file maskbake creates in a folder goes through an output set (begin, add, commit or
 * release): it is written into a private staging folder (DIR/.maskbake-PID-XXXXXX, mkdtemp, mode
 * 0700, so nothing can be planted there and writers that open files by path, OIIO and tinygltf,
 * are safe), then moved into place by the commit. Single files outside a folder's set (a log)
 * use mb_file_create_new (maskbake.h).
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
    const char *force_hint; /* what a refusal tells the user to do ("use --force"); NULL: MB_OUTPUT_FORCE_HINT */
} mb_output_set_options;

/* What the guard's and a set's refusals tell the user to do ("...; set force to replace it")
 * when the caller gives no hint of its own (a command gives "use --force"). */
#define MB_OUTPUT_FORCE_HINT "set force"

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

/* ---------------------------------------------------------------- the output guard (output/guard.c)
 *
 * Decides, before anything is written, whether a command's outputs may replace what is on disk.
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
 *    sets (DIR/.maskbake.owned, above) lists it with its very bytes (a file a user
 *    edited, whatever its mtime, or put there is theirs). A folder without a record, baked by
 *    an older maskbake, is judged by its report.json: a maskbake report (a "version" string
 *    and an "outputs" array) that lists a file of that name, the file not newer than it. An
 *    interrupted commit in the folder is finished first. Otherwise the caller's force flag is
 *    needed. -> MB_ERR_OUTPUT (exit 4), as `maskbake pack` does for an existing output.
 * An input that cannot be parsed well enough to list its references (a .gltf that is not
 * JSON, a truncated .glb) is MB_ERR_INPUT: its references are unknown, so nothing is safe.
 */

/* Checks outputs[0..output_count) against inputs[0..input_count) (NULL entries are skipped)
 * with the two rules above; force lifts rule 2 only, whose refusal says force_hint (NULL:
 * MB_OUTPUT_FORCE_HINT). Reads files, writes nothing. The error
 * is one line naming the output and the input (or referencing input) it collides with. Each
 * file it reads to the end (an OBJ, an MTL) is hashed into digests when they are given (may
 * be NULL), so a stamp taken next need not read it again. */
mb_result mb_output_guard_check(const char *const *inputs, size_t input_count,
                                const char *const *outputs, size_t output_count, int force,
                                const char *force_hint, mb_file_digests *digests, mb_error *err);

/* Rule 2 alone, for outputs whose force differs from file to file (so rule 1 can read the
 * inputs once for all of them): the first existing output a previous bake did not write, and
 * how many there are. -> MB_ERR_OUTPUT. */
mb_result mb_output_guard_replacements(const char *const *outputs, size_t count, const char *force_hint,
                                       mb_error *err);

/* Resolves path to an absolute, symlink-free path: realpath when it exists, else the resolved
 * parent plus the last component ("." and ".." applied lexically), so a path not yet created
 * resolves to where it would be. Returns 0 when the result does not fit in PATH_MAX or the
 * working directory itself cannot be resolved. */
int mb_path_resolve(const char *path, char *out);

/* ---------------------------------------------------------------- staged files
 * Files a command writes outside a bake's output set (maskbake preview's sheet, maskbake
 * report's page and sheet, a batch's summary, index.html and JUnit file) are staged each in the
 * output set of its folder (above) and committed together, so that folder's record lists
 * them with their bytes: a later bake, --skip-unchanged or ownership check sees the files as
 * they are. The sets keep their group's other files (a redrawn sheet removes nothing). */
typedef struct mb_output_stage mb_output_stage;

/* Whether the existing file path may be replaced by a staged write: yes when nothing is there,
 * with force, when its folder's record owns it (its very bytes), or when allowed (the caller
 * knows it is maskbake's another way: a tag, an older maskbake's file in a folder without a
 * record). Else MB_ERR_OUTPUT (exit 4) naming it and saying force_hint (NULL: MB_OUTPUT_FORCE_HINT).
 * An interrupted commit there is finished first. */
mb_result mb_output_guard_may_replace(const char *path, int allowed, int force, const char *force_hint,
                                      mb_error *err);

/* A new, empty stage (NULL without memory). Its sets are named group ([A-Za-z0-9._-]), except
 * in a folder whose record lists the file follow (may be NULL): there they join follow's set,
 * so a sheet drawn for a bake's report.json is of that bake's set, and a rebake that no longer
 * writes it removes it as it removes its other stale files. force: replace files the record
 * does not own (a command's --force), force_hint what refusals say (copied; NULL: the default). */
mb_output_stage *mb_output_stage_new(const char *group, const char *follow, int force, const char *force_hint);

/* Stages path (in the set of its folder, begun on first use) after mb_output_guard_may_replace
 * allowed it; *staged gets the path to write it at, valid until mb_output_stage_free. */
mb_result mb_output_stage_add(mb_output_stage *st, const char *path, int allowed, const char **staged, mb_error *err);

/* Commits every set of the stage, in the order they were begun (the first error stops). */
mb_result mb_output_stage_commit(mb_output_stage *st, mb_error *err);

/* Removes what is left staged and frees st (NULL is ignored). */
void mb_output_stage_free(mb_output_stage *st);

#ifdef __cplusplus
}
#endif

#endif /* MASKBAKE_OUTPUT_H */
