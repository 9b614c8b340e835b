/* ao_paths.h - the bake's AO rays traced through each of Embree's query paths, for benchmarks.
 *
 * bench_collect_hits rasterizes and projects a low poly exactly as mb_bake does at
 * supersample 1 and records every covered texel's hit in tile order, so the rays traced from
 * them are the bake's own: ray i of texel t has the sampler's point (t, i, n), the direction
 * mb_ao_direction gives and the origin mb_offset_ray_origin gives. bench_trace then traces all of
 * them through one path (single rays, packets of one texel's rays, or streams), generating the
 * rays inside the timed loop as the bake does, and counts the open ones. Every path traces the
 * same rays, so every path's open count must be the bake's.
 */
#ifndef MB_BENCH_AO_PATHS_H
#define MB_BENCH_AO_PATHS_H

#include "bake/ao.h"
#include "bake/project.h"
#include "bake/raster.h"
#include "bake/sampler.h"
#include "bake/scene.h"

typedef struct bench_hit {
    float org[3], t[3], b[3]; /* offset origin and the shading normal's tangent frame */
    mb_surface_hit hit;
    uint64_t texel;
} bench_hit;

typedef struct bench_hits {
    bench_hit *items; /* covered texels whose projection hit, in tile order */
    size_t count;
    uint64_t projection_rays;
} bench_hits;

/* Projects every covered texel centre of low at width x height (tiles of tile_size, the bake's
 * rule) onto scene with the bake's default search distances front/back (world units), on
 * `threads` threads; the result is the same for any thread count. Free with bench_hits_free. */
mb_result bench_collect_hits(const mb_scene *scene, const mb_mesh *low, int width, int height, int tile_size,
                             double front, double back, int threads, bench_hits *out, mb_error *err);
void bench_hits_free(bench_hits *h);

typedef enum bench_path_kind {
    BENCH_PATH_SINGLE,   /* rtcOccluded1 per ray */
    BENCH_PATH_PACKET,   /* rtcOccluded4/8/16 over a texel's rays, valid mask for the remainder */
    BENCH_PATH_STREAM1M, /* rtcOccluded1M over the rays of `texels` texels (AOS stream); 16
                            texels, incoherent, is the bake's stream at 64 samples (bake/ao.c
                            streams a tile row's rays 1,024 at a time) */
    BENCH_PATH_STREAMNM  /* rtcOccludedNM: a texel's rays as a stream of `width`-wide packets */
} bench_path_kind;

typedef struct bench_path {
    const char *name;
    bench_path_kind kind;
    int width;       /* packet width (PACKET, STREAMNM) */
    int texels;      /* texels per stream call (STREAM1M) */
    int coherent;    /* RTC_INTERSECT_CONTEXT_FLAG_COHERENT on the context */
    int octant_sort; /* STREAM1M: rays ordered by direction octant (stable, texel order within) */
} bench_path;

/* The paths bench_ao compares, the single-ray loop first. */

/* The index in bench_paths of the bake's own path: 16 texels' rays as an incoherent stream. */
int bench_bake_path(void);
const bench_path *bench_paths(int *count);

typedef struct bench_trace_result {
    double wall, cpu; /* seconds: wall clock, and process CPU (all threads) */
    uint64_t rays, open;
} bench_trace_result;

/* Traces the n rays of every hit through path on `threads` threads with tfar (unit frame).
 * Returns rays = 0 when a buffer could not be allocated. The single-ray path also stores each
 * hit's open rays in hit_open[hit] when hit_open is not NULL (the others ignore it). */
bench_trace_result bench_trace(const bench_path *path, const mb_scene *scene, const bench_hits *hits,
                               const mb_sampler *sampler, float tfar, uint32_t n, int threads, uint32_t *hit_open);

/* Flush-to-zero and denormals-are-zero on the calling thread, as mb_bake's tile threads run. */
void bench_set_ftz_daz(void);

/* Process CPU seconds (user + system, all threads). */
double bench_cpu_seconds(void);

#endif
