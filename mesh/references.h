/* references.h - the files a mesh file reads besides itself, listed without loading it: a
 * glTF's buffers[].uri and images[].uri (relative, percent-decoded; data: and other scheme URIs
 * skipped), a GLB's JSON chunk's external URIs, an OBJ's `mtllib` files and the texture maps
 * inside them (map_*, bump, disp, decal, refl, norm), a PLY's `comment TextureFile` names; a
 * part folder's mesh files (mesh_format.h), each followed by the files it references.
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

#ifdef __cplusplus
extern "C" {
#endif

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
 * .glb, .obj with its .mtl files, .ply; other formats reference nothing), or for a part folder
 * its mesh files (via -1) and theirs. A mesh file or folder that is not a regular file or
 * cannot be opened or listed lists nothing (its loader reports it). Each file read
 * to its end (an OBJ, an MTL) is hashed into digests (may be NULL), so a hash taken next need
 * not read it again. MB_ERR_INPUT naming the file when a .gltf or .glb cannot be parsed well
 * enough to list its references; MB_ERR_NOMEM. */
mb_result mb_mesh_references_list(const char *path, mb_file_digests *digests, mb_mesh_references *refs,
                                  mb_error *err);

void mb_mesh_references_free(mb_mesh_references *refs);

/* name joined to dir ("dir/name"; an absolute name as it is), as every reference is resolved,
 * into out; 0 when it does not fit. */
int mb_reference_join(const char *dir, const char *name, char out[PATH_MAX]);

/* The file a glTF at gltf_path names by uri (percent-decoded, relative to its folder) into out;
 * 0 for a URI with a scheme (data:, http:) or one that does not fit: no file beside the glTF. */
int mb_reference_gltf_uri(const char *gltf_path, const char *uri, char out[PATH_MAX]);

/* An MTL texture statement (`map_Kd [-options] file`, bump, disp, decal, refl, norm) as the
 * reference listing reads it. */
typedef struct mb_mtl_map {
    char statement[32];    /* "map_Kd", as written */
    char name[PATH_MAX];   /* the file as written: the rest of the line after the options */
    double offset[3];      /* -o u v w (0 0 0) */
    double scale[3];       /* -s u v w (1 1 1) */
    int clamp;             /* -clamp on */
    int channel;           /* -imfchan r|g|b: 0, 1, 2 (others 0) */
    double bump_multiplier; /* -bm (1) */
} mb_mtl_map;

/* Parses line (len bytes, no newline) into *map; 0 when it is no texture statement. */
int mb_mtl_map_parse(const char *line, size_t len, mb_mtl_map *map);

/* The directory part of path ("." when there is none, "/" for a file at the root), in out: the
 * folder a file's relative references resolve against. */
void mb_reference_dir(const char *path, char out[PATH_MAX]);

#ifdef __cplusplus
}
#endif

#endif
