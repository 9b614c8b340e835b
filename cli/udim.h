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
#define MB_UDIM_NAME_DEFAULT ".<UDIM>" /* mask.png -> mask.1001.png (Mari, Substance) */
#define MB_UDIM_NAME_MAX 64 /* bytes of a pattern, and of its expansion */

/* The UDIM tile of triangle t of m (which has UVs), or 0 when its UV centroid lies in none
 * (u or the upward v outside [0, 10), or not finite). */
int mb_udim_of_triangle(const mb_mesh *m, size_t t);

/* Expands a --udim-name pattern (what goes before a file's extension; "" means
 * MB_UDIM_NAME_DEFAULT) for tile udim into out (size bytes): <UDIM> is the tile, <U> and <V> its
 * column and row counted from 1 (Mudbox's "_u1_v1" is "_u<U>_v<V>"). Returns 0, with why (n
 * bytes) saying what is wrong, for a pattern that is not one: another <token>, a byte other than
 * ASCII letters, digits, '-', '_' and '.', neither
 * <UDIM> nor both <U> and <V> (two tiles would share a name), or longer than MB_UDIM_NAME_MAX. */
int mb_udim_name(const char *pattern, int udim, char *out, size_t size, char *why, size_t n);

/* Marks the tiles the triangles of m use: used[g * MB_UDIM_COUNT + i] = 1 for tile
 * MB_UDIM_FIRST + i, with g the triangle's material when by_material (used then holds
 * m->material_count * MB_UDIM_COUNT bytes), else 0 (MB_UDIM_COUNT bytes); the caller zeroes it.
 * MB_ERR_INPUT naming path, the first such triangle and the UVs' range when a triangle lies in
 * no tile. */
mb_result mb_udim_tiles_used(const mb_mesh *m, const char *path, int by_material, unsigned char *used,
                             mb_error *err);

#endif
