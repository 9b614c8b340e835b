/* sculpt_files.h - the sculpt fixture as a sculpting tool exports it, for the benchmarks that
 * read files (bench_mesh_load, bench_e2e). */
#ifndef MB_BENCH_SCULPT_FILES_H
#define MB_BENCH_SCULPT_FILES_H

#include "maskbake.h"

/* The sculpt fixture (mb_fixture_sculpt) of about `triangles` high-poly triangles, with smooth
 * vertex normals and a spherical UV map: per vertex into *vertex_uv (2 floats each, OBJ's
 * v-up convention, caller frees) and per corner into high->uvs (glTF's v-down convention).
 * low may be NULL; otherwise it receives the fixture's 1200-triangle low poly. */
mb_result bench_sculpt_with_attributes(size_t triangles, mb_mesh *low, mb_mesh *high, float **vertex_uv,
                                       mb_error *err);

/* Writes high as a smooth-shaded sculpt export: "%.6f" v and vt, "%.4f" vn, one of each per
 * vertex, f v/t/n corners, one usemtl, and DIR/sculpt.mtl next to it (dir = the OBJ's folder).
 * Returns 1 on success. */
int bench_write_sculpt_obj(const char *path, const char *dir, const mb_mesh *high, const float *vertex_uv);

#endif
