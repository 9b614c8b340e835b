/* budget.h - the memory a bake will hold, estimated before anything is allocated, against the
 * memory this process can still get (internal to bake/).
 *
 * The estimate is "about": it counts what grows with the map and with the high poly, the fixed
 * few megabytes of code and buffers every run has are left out. Per texel: 4 bytes per requested
 * signal plane, coverage and miss (2), adaptive AO's ray and error planes (8), a validity byte
 * per pass that does not read the
 * projection, and padding's scratch at its peak (the validity mask, frontier dilation's state
 * and frontier lists, or push-pull's pyramid). Per high-poly vertex and triangle: the scene's
 * float vertices, computed shading normals when the mesh has none, Embree's BVH at its build
 * peak (MB_BUDGET_BVH_BUILD_BYTES, measured) and the curvature pass's per-vertex sums. Per
 * thread: the tile buffers (with the default footprint, a row of refined texels' positions).
 * The high poly's textures are counted when a pass opens them (mb_hit_textures_reserve: each
 * image a bake reads, from its header, before it is decoded).
 */
#ifndef MB_BAKE_BUDGET_H
#define MB_BAKE_BUDGET_H

#include "maskbake.h"

/* Bytes per triangle Embree holds at the peak of a robust MEDIUM build (bench_bvh's "build peak"
 * of the 2.1M-triangle sculpt: the final BVH plus the builder's primitive references). */
#define MB_BUDGET_BVH_BUILD_BYTES 112u

typedef struct mb_memory_estimate {
    uint64_t texels;  /* the planes, masks and padding scratch */
    uint64_t threads; /* per-thread tile buffers, all threads */
    uint64_t scene;   /* the high poly's scene and per-vertex pass data (0 without a high poly) */
    uint64_t total;
} mb_memory_estimate;

/* Bytes the scene of high holds at the peak of its build: float vertices (and shading normals
 * when high has none) and the BVH. */
uint64_t mb_budget_scene_bytes(const mb_mesh *high);

/* Resident bytes a bake's first texture lookup adds beside its image's own: OpenImageIO's
 * texture system, image cache and readers (measured: a 64^2 occlusion texture added 102 MiB to
 * the peak RSS of a 256^2 DamagedHelmet bake, 2 threads). Counted once a bake that reads any. */
#define MB_BUDGET_TEXTURE_SYSTEM_BYTES (100u * 1024u * 1024u)

/* Bytes the texture system holds for one decoded image of width x height x channels: 4-byte
 * floats and the MIP levels below it (a third more). */
uint64_t mb_budget_texture_bytes(int width, int height, int channels);

/* Bytes a bake's textures hold: MB_BUDGET_TEXTURE_SYSTEM_BYTES and the images' bytes (images:
 * their sum of mb_budget_texture_bytes), of which the texture cache keeps at most
 * MB_TEXTURE_CACHE_MB beyond the largest image (its tile in use). */
uint64_t mb_budget_textures_bytes(uint64_t images, uint64_t largest);

/* What a bake with the resolved options st (mb_bake_resolve_options) will allocate, over high
 * (NULL: the scene is not counted, as when the high poly is not loaded yet). */
void mb_bake_estimate_memory(const mb_bake_stats *st, const mb_mesh *high, mb_memory_estimate *out);

/* Bytes this process can still allocate: the least of MemAvailable (/proc/meminfo, else
 * _SC_AVPHYS_PAGES), RLIMIT_AS minus the address space in use and RLIMIT_DATA minus the data
 * in use; UINT64_MAX when none is known. */
uint64_t mb_memory_available(void);

/* MB_ERR_NOMEM "WHAT needs about X GiB, Y GiB available" when needed exceeds what is available,
 * else MB_OK. */
mb_result mb_memory_check(const char *what, uint64_t needed, mb_error *err);

#endif
