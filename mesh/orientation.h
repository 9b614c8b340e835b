/* orientation.h - which parts of a mesh are closed, and which of those are inside out (internal to
 * the library; used by bake/'s scene for the default back-face rule, MB_BACKFACE_AUTO). */
#ifndef MB_MESH_ORIENTATION_H
#define MB_MESH_ORIENTATION_H

#include "maskbake.h"

/* What a triangle's part is, as its shape says. */
enum {
    MB_PART_OPEN = 0,  /* open, or its triangles face both ways: the shape does not say */
    MB_PART_OUTWARD,   /* closed, facing outward */
    MB_PART_INSIDE_OUT /* closed, facing inward */
};

/* state[t] (mesh->triangle_count bytes, caller-owned) = the MB_PART_* of triangle t's part. A part
 * is a set of triangles connected through welded vertices; it is closed when every welded edge of
 * it is used by exactly two of its triangles, once each way as they face (a triangle faces the
 * way the file's normals say, else its winding); a closed part faces inward when the volume it
 * encloses is negative. *closed and *inside_out count the triangles of closed parts and of those
 * facing inward. Linear in the mesh plus a sort of each vertex's few edges; deterministic.
 * MB_ERR_NOMEM when out of memory. */
mb_result mb_mesh_part_orientation(const mb_mesh *mesh, uint8_t *state, size_t *closed, size_t *inside_out,
                                   mb_error *err);

#endif
