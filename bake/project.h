/* project.h - low poly to high poly: the texel sample's point on the low poly is searched for
 * on the high poly along the low poly's welded averaged normal, or from an explicit cage
 * (internal to bake/).
 *
 * Without a cage, two rays leave the sample point P: along +N up to ray_front and along -N up to
 * ray_back; the hit nearest to P wins (a tie goes to the front ray). N is interpolated from
 * welded normals, so the rays of the two sides of a hard edge or a UV seam agree and no gap opens.
 * With a cage, one ray goes from the cage's corresponding point C through P and on by ray_back;
 * its first hit wins. Only the high poly is hit; the floor is invisible to projection rays.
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
    float ray_front, ray_back; /* search distances, scene units (INFINITY allowed) */
} mb_projector;

/* Where a projection landed on the high poly, in the scene's re-centred frame. */
typedef struct mb_surface_hit {
    uint32_t triangle;          /* high-poly triangle */
    float u, v;                 /* Embree's barycentrics (of corners 1 and 2) */
    float position[3];          /* w*v0 + u*v1 + v*v2 in double, rounded once: exact on the
                                   triangle, unlike org + t*dir */
    float shading_normal[3];    /* interpolated high-poly vertex normal, unit */
    float geometric_normal[3];  /* triangle normal, unit, flipped to the shading normal's side */
} mb_surface_hit;

/* Projects one covered texel sample (sample->triangle != MB_NO_TRIANGLE). Returns 1 and fills
 * *hit on a hit, 0 on a miss; adds the rays cast (1 or 2) to *rays. Thread-safe. */
int mb_project_sample(const mb_projector *p, const mb_texel_sample *sample, mb_surface_hit *hit,
                      uint64_t *rays);

/* Fills *hit from a high-poly triangle and Embree's (u, v): position from barycentrics,
 * shading and geometric normals. Exposed so the benchmark and AO tests build hits the same way. */
void mb_surface_hit_from_triangle(const mb_scene *scene, uint32_t triangle, float u, float v,
                                  mb_surface_hit *hit);

#endif
