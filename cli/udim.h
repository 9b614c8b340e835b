/* udim.h - UDIM tiles of a low poly's UVs (`bake --udim`, `plan --udim`): which tile each
 * triangle belongs to and which tiles a mesh uses.
 *
 * A tile is 1001 + column + 10 * row, for u in [column, column + 1) and v in [row, row + 1)
 * counted upwards (Mari's and Substance's numbering, v as OBJ stores it). A triangle belongs to
 * the tile of its UV centroid, the tile mb_raster_uv_tile gives and --uv-wrap repeat moves it
 * from (maskbake's UVs run downwards, so row = -that tile's v). Tiles 1001..1100 exist.
 */
#ifndef MB_CLI_UDIM_H
#define MB_CLI_UDIM_H

#include "maskbake.h"

#define MB_UDIM_FIRST 1001
#define MB_UDIM_COUNT 100 /* tiles 1001..1100: ten columns, ten rows */

/* The UDIM tile of triangle t of m (which has UVs), or 0 when its UV centroid lies in none
 * (u or the upward v outside [0, 10), or not finite). */
int mb_udim_of_triangle(const mb_mesh *m, size_t t);

/* Marks the tiles the triangles of m use: used[g * MB_UDIM_COUNT + i] = 1 for tile
 * MB_UDIM_FIRST + i, with g the triangle's material when by_material (used then holds
 * m->material_count * MB_UDIM_COUNT bytes), else 0 (MB_UDIM_COUNT bytes); the caller zeroes it.
 * MB_ERR_INPUT naming path, the first such triangle and the UVs' range when a triangle lies in
 * no tile. */
mb_result mb_udim_tiles_used(const mb_mesh *m, const char *path, int by_material, unsigned char *used,
                             mb_error *err);

#endif
