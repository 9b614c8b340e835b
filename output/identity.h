/* identity.h - the identity of a bake: one XXH3-64 of every byte the bake reads, of its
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
#ifndef MB_OUTPUT_IDENTITY_H
#define MB_OUTPUT_IDENTITY_H

#include "core/file_digest.h"
#include "maskbake.h"

#include <stddef.h>
#include <stdint.h>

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

#endif
