/* ao.h - ambient occlusion at a high-poly hit: the unoccluded cosine-weighted fraction
 * A = (1/pi) * integral of V(w) cos(theta) dw, estimated with 0/1 visibility rays
 * (1 = open, the value HDRP's mask map holds in G) (internal to bake/).
 *
 * - Rays leave from the hit point offset along the geometric normal by 2^-15 of the hit
 *   triangle's extent (mb_offset_ray_origin), in the scene's unit frame; tnear is then 0.
 *   No length in this pass is absolute, so the same shape baked at any size or distance from
 *   the origin gives the same AO (tests/bake_numerics.c proves it from 1e-6 to 1e6 units).
 * - Directions are cosine-distributed around the shading normal. Where the shading normal tilts
 *   away from the triangle, part of that lobe points below the geometric surface; those
 *   directions are REFLECTED about the geometric plane rather than counted as occluded, so
 *   smooth-shaded convex low-resolution high polys do not darken along their silhouettes
 *   (the "shadow terminator"). On flat geometry (shading == geometric normal) nothing changes.
 * - Occluders: the high poly and the optional floor (ray mask -1); tfar = the AO distance
 *   (INFINITY allowed).
 */
#ifndef MB_BAKE_AO_H
#define MB_BAKE_AO_H

#include "bake/project.h"
#include "bake/sampler.h"

typedef struct mb_ao_tracer {
    const mb_scene *scene;      /* built */
    const mb_sampler *sampler;  /* where sample i of a texel goes */
    float distance;             /* occluder search distance, world units (INFINITY = unlimited) */
} mb_ao_tracer;

/* Traces the AO rays with sample indices first .. first+count-1 (of total for this texel) from
 * hit; returns how many found no occluder. Thread-safe; allocates nothing. */
uint32_t mb_ao_trace(const mb_ao_tracer *t, const mb_surface_hit *hit, uint64_t texel,
                     uint32_t first, uint32_t count, uint32_t total);

/* A run of one texel's AO rays: sample indices first .. first+count-1 of total, from hit. */
typedef struct mb_ao_run {
    const mb_surface_hit *hit;
    uint64_t texel;
    uint32_t first, count, total;
} mb_ao_run;

/* Traces the rays of runs[0..count) (neighbouring texels' runs of a row, say) as streams of up
 * to 1024 rays; open[r] = how many rays of run r found no occluder, exactly mb_ao_trace's
 * answer for that run. Thread-safe; allocates nothing. */
void mb_ao_trace_runs(const mb_ao_tracer *t, const mb_ao_run *runs, uint32_t count, uint32_t *open);

/* mb_ao_trace_runs that also sums, per run, the directions of its open rays into bent[r] (world
 * and scene frames differ by a uniform scale, so these are world directions): the bent normal's
 * estimate, from the same rays and the same open counts. */
void mb_ao_trace_runs_bent(const mb_ao_tracer *t, const mb_ao_run *runs, uint32_t count, uint32_t *open,
                           double (*bent)[3]);

/* Offsets p along the unit normal n (pointing to the side rays leave) by 2^-15 * extent, where
 * extent is the largest |coordinate| of the corners of the triangle p lies on (mb_surface_hit).
 * Why this size: p is rebuilt from barycentrics on exact float corners, so it lies on the
 * triangle's plane up to its float rounding (2^-24 * extent per axis), and Embree's distance to
 * that plane is computed from corners relative to the ray origin, with an error of a few
 * 2^-24 * extent. 2^-15 * extent is over 100 times both, and scales with the triangle, not
 * with the scene: it is the Waechter-Binder ulp offset (Ray Tracing Gems ch. 6, 256 ulps of
 * |p|) made relative to the triangle's coordinates, which also covers points near the origin,
 * where their fixed absolute step is not scale-free. */
void mb_offset_ray_origin(const float p[3], const float n[3], float extent, float out[3]);

/* The world direction of AO sample (sample point uv) at hit: cosine lobe around the shading
 * normal, reflected to the geometric side when it falls below it. t, b complete the shading
 * normal (mb_orthonormal_basis). */
void mb_ao_direction(const mb_surface_hit *hit, const float t[3], const float b[3],
                     const float uv[2], float dir[3]);

/* mb_ao_direction of uv[0..n) into dir[0..n), eight at a time where the CPU has AVX2 (one by
 * one elsewhere): the same operations in the same order, so the same bits (tested); the AO
 * pass makes its rays' directions here. */
void mb_ao_directions(const mb_surface_hit *hit, const float t[3], const float b[3], const float (*uv)[2],
                      uint32_t n, float (*dir)[3]);

#endif
