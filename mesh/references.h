/* references.h - the files a mesh file reads besides itself, listed without loading it: a
 * glTF's buffers[].uri and images[].uri (relative, percent-decoded; data: and other scheme URIs
 * skipped), a GLB's JSON chunk's external URIs, an OBJ's `mtllib` files and the texture maps
 * inside them (map_*, bump, disp, decal, refl, norm), a PLY's `comment TextureFile` names.
 *
 * A name that can be read two ways is listed both ways: the rest of the line and each word
 * alone (OBJ allows several mtllib files on one line; Blender writes names with spaces), and
 * with slashes for a Windows exporter's backslashes. A referenced file that does not exist is
 * listed all the same: whoever reads the list decides what a missing file means. The output
 * guard (nothing may be written over such a file) and the bake's identity (every byte a bake
 * reads) are its two readers.
 */
#ifndef MB_MESH_REFERENCES_H
#define MB_MESH_REFERENCES_H

#include "core/file_digest.h"
#include "maskbake.h"

#include <limits.h>
#include <stddef.h>

/* One referenced file. */
typedef struct mb_mesh_reference {
    char *path; /* where a reader opens it: name joined to the referencing file's folder */
    char *name; /* as the referencing file writes it (a glTF URI percent-decoded) */
    int via;    /* the index, in the same list, of the file that names it (an OBJ's .mtl for
                   its maps), or -1 when the mesh file itself names it */
} mb_mesh_reference;

/* A list of referenced files; zero-initialised is empty, mb_mesh_references_free releases it. */
typedef struct mb_mesh_references {
    mb_mesh_reference *items;
    size_t count, capacity;
} mb_mesh_references;

/* Appends to *refs the files the mesh file at path references, chosen by its extension (.gltf,
 * .glb, .obj with its .mtl files, .ply; other formats reference nothing). A mesh file that is
 * not a regular file or cannot be opened lists nothing (its loader reports it). Each file read
 * to its end (an OBJ, an MTL) is hashed into digests (may be NULL), so a hash taken next need
 * not read it again. MB_ERR_INPUT naming the file when a .gltf or .glb cannot be parsed well
 * enough to list its references; MB_ERR_NOMEM. */
mb_result mb_mesh_references_list(const char *path, mb_file_digests *digests, mb_mesh_references *refs,
                                  mb_error *err);

void mb_mesh_references_free(mb_mesh_references *refs);

/* The directory part of path ("." when there is none, "/" for a file at the root), in out: the
 * folder a file's relative references resolve against. */
void mb_reference_dir(const char *path, char out[PATH_MAX]);

#endif
