/* project.h - low poly to high poly: the texel sample's point on the low poly is searched for
 * on the high poly along the low poly's welded averaged normal, or from an explicit cage
 * (internal to bake/).
 *
 * Without a cage, the search runs along the line through the sample point P from ray_front
 * outside (+N) to ray_back inside (-N), one ray cast inward from the outer end (cut where the
 * line leaves the high poly's bounds). Under MB_PROJECTION_CAGE_FIRST (the default) its first
 * hit wins, as a cage pushed out by ray_front would give. Under MB_PROJECTION_NEAREST a context
 * filter keeps the nearest hit of each side of P and the one nearest to P wins (a tie goes to
 * the outer side), except that under MB_BACKFACE_FLIP a front-facing hit beats a back-facing
 * one (below). N is interpolated from
 * welded normals, so the rays of the two sides of a hard edge or a UV seam agree and no gap opens.
 * With a cage, one ray goes from the cage's corresponding point C through P and on by ray_back;
 * its first hit wins. Only the high poly is hit; the floor is invisible to projection rays.
 *
 * Scale: rays are traced in the scene's unit frame (scene.h) with tnear = 0; the search
 * distances are the only lengths, and they are converted from world units. A high poly coplanar
 * with the low lies inside the search line, not at an end of it, so it is found.
 *
 * Back faces: a hit is back-facing when its surface normal (the geometric normal oriented to
 * the shading normal's side, the normal the AO hemisphere stands on) points away from the side
 * the projection comes from: the low poly's outward normal N, or with a cage, the cage's side.
 * The projector's rule (mb_backface_mode) then
 * - FLIP (default): keeps the hit and negates both normals, so the hemisphere faces that side:
 *   an inside-out (reversed winding) high poly bakes like the right one. Of the two sides'
 *   nearest hits, a front-facing one wins over a back-facing one at any distance, so the low poly of
 *   a thin plate bakes its own side, not whichever side rounding puts nearer;
 * - IGNORE: skips back-facing surfaces during traversal (an Embree context filter), so the ray
 *   goes on to the next front-facing one or misses, as xNormal's "ignore back-face hits";
 * - KEEP: keeps the hit and its normals as they are.
 */
#ifndef MB_BAKE_PROJECT_H
#define MB_BAKE_PROJECT_H

#include "bake/raster.h"
#include "bake/scene.h"

typedef struct mb_projector {
    const mb_scene *scene;     /* built */
    const mb_mesh *low;        /* the low poly (world positions) */
    const float *low_normals;  /* 3 * low->vertex_count welded averaged normals */
    const mb_mesh *cage;       /* same topology as low, or NULL */
    float ray_front, ray_back; /* search distances, world units (INFINITY allowed) */
    mb_backface_mode backface; /* what a back-facing hit does; zero = MB_BACKFACE_FLIP */
    mb_projection_rule rule;   /* without a cage: first hit from outside or nearest; zero = CAGE_FIRST */
    const uint32_t *high_groups; /* bake groups: only high triangles t with high_groups[t] == group are
                                  met (the others are passed through); NULL: every triangle */
    uint32_t group;
} mb_projector;

/* Where a projection landed on the high poly, in the scene's unit frame. */
typedef struct mb_surface_hit {
    uint32_t triangle;          /* high-poly triangle */
    float u, v;                 /* Embree's barycentrics (of corners 1 and 2) */
    float position[3];          /* w*v0 + u*v1 + v*v2 in double, rounded once: exact on the
                                   triangle, unlike org + t*dir */
    float shading_normal[3];    /* interpolated high-poly vertex normal, unit */
    float geometric_normal[3];  /* triangle normal, unit, flipped to the shading normal's side */
    float extent;               /* largest |coordinate| of the triangle's corners: the scale of
                                   the rounding error of everything computed on it (ao.h) */
    int backfacing;             /* the projection met a back-facing surface (see above) */
    int outside_in_differs;     /* MB_PROJECTION_NEAREST without a cage: the hit is not the first
                                   surface the ray met coming in from outside (what CAGE_FIRST
                                   takes), known from the same ray; else 0 */
} mb_surface_hit;

/* Projects one covered texel sample (sample->triangle != MB_NO_TRIANGLE). Returns 1 and fills
 * *hit on a hit, 0 on a miss; adds the ray cast (1) to *rays. hit->backfacing is set in
 * both cases: the returned hit is back-facing (FLIP: its normals are already negated; KEEP), or
 * with IGNORE, a back-facing surface was passed over (the sample may then miss). Thread-safe. */
int mb_project_sample(const mb_projector *p, const mb_texel_sample *sample, mb_surface_hit *hit,
                      uint64_t *rays);

/* What a bake's projections met (mb_bake_stats.projection_samples, projection_hits,
 * backface_hits, outside_in_differs): sample positions projected, those whose rays met the high
 * poly (under MB_BACKFACE_IGNORE also those that met only back faces), those that met a
 * back-facing one, those whose hit is not the outside-in first hit. */
typedef struct mb_projection_tally {
    uint64_t samples, met, backfacing, outside_in_differs;
} mb_projection_tally;

/* mb_project_sample, counting the sample into *tally: every projection of a bake goes through
 * here (the projection pass and normal-variance's own footprint), so the counts cover them all. */
static inline int mb_project_sample_tallied(const mb_projector *p, const mb_texel_sample *sample,
                                            mb_surface_hit *hit, uint64_t *rays, mb_projection_tally *tally)
{
    int found = mb_project_sample(p, sample, hit, rays);
    tally->samples++;
    tally->met += (uint64_t)(found || hit->backfacing);
    tally->backfacing += (uint64_t)hit->backfacing;
    tally->outside_in_differs += (uint64_t)hit->outside_in_differs;
    return found;
}

/* Projects every covered sample of samples[0..count) (uncovered ones get found[i] = 0): found[i]
 * and hits[i] are what mb_project_sample gives for samples[i]. Up to 64 covered samples at a
 * time go through each step together (all their rays, then the choices), each ray traced alone
 * with rtcIntersect1. Adds the rays cast to *rays and, when
 * tally is not NULL, the samples to *tally (mb_projection_tally). Thread-safe; allocates
 * nothing. */
void mb_project_samples(const mb_projector *p, const mb_texel_sample *samples, size_t count, mb_surface_hit *hits,
                        uint8_t *found, uint64_t *rays, mb_projection_tally *tally);

/* mb_project_samples with each step's rays given to Embree as one rtcIntersect1M stream: the
 * same hits bit for bit, but no faster on closest-hit rays this long (bench_project measures
 * both), so the bake does not use it. */
void mb_project_samples_streamed(const mb_projector *p, const mb_texel_sample *samples, size_t count,
                                 mb_surface_hit *hits, uint8_t *found, uint64_t *rays, mb_projection_tally *tally);

/* Fills *hit from a high-poly triangle and Embree's (u, v): position from barycentrics,
 * shading and geometric normals, extent; backfacing 0. Exposed so the benchmark and AO tests
 * build hits the same way. */
void mb_surface_hit_from_triangle(const mb_scene *scene, uint32_t triangle, float u, float v,
                                  mb_surface_hit *hit);

/* Checks that cage can stand in for low's positions: mb_mesh_validate, the same triangle count,
 * and the same connectivity corner by corner once each mesh's vertices are welded by position
 * (a cage re-exported with another triangle or vertex order would project from the wrong
 * points; different splits at seams or hard edges are fine). MB_ERR_INPUT names the first
 * differing triangle. */
mb_result mb_cage_check(const mb_mesh *low, const mb_mesh *cage, mb_error *err);

/* Number of cage vertices that do not lie outside the low poly: offset along the welded normal
 * (low_normals, 3 per vertex) at most 1e-6 of the low poly's bounding-box diagonal. A cage must
 * enclose the low poly; where it does not, its rays start on or under the surface and miss
 * or hit the wrong side. Corners are matched triangle by triangle. low and cage have passed
 * mb_cage_check. */
size_t mb_cage_vertices_not_enclosing(const mb_mesh *low, const mb_mesh *cage, const float *low_normals);

#endif
