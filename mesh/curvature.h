/* curvature.h - discrete mean curvature of a triangle mesh and the scale-free normalisation the
 * curvature signal uses (implemented in curvature.c; internal to the library).
 *
 * The operator is the cotangent Laplace-Beltrami of Meyer, Desbrun, Schroeder and Barr ("Discrete
 * differential-geometry operators for triangulated 2-manifolds", 2003): at vertex i,
 *   K(i) = 1 / (2 A_mixed(i)) * sum over edges ij of (cot alpha_ij + cot beta_ij) (x_i - x_j),
 * K = 2 H n, so H = K . n / 2 with n the welded angle-weighted vertex normal. Vertices at one
 * position are welded first, so UV seams and normal splits are not borders. H is signed:
 * positive where the surface is convex (bends away from its outward, counter-clockwise normal),
 * 1/r on a sphere of radius r, exactly 0 on a plane. Border vertices get the one-sided estimate.
 */
#ifndef MB_MESH_CURVATURE_H
#define MB_MESH_CURVATURE_H

#include "maskbake.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Signed mean curvature H per vertex (1 / scene units) into h (vertex_count floats); area, when
 * not NULL, receives each welded vertex's mixed Voronoi area once (on the lowest-index vertex of
 * its position, 0 on the others), the weights mb_curvature_scale uses. Triangles of zero area
 * are skipped; a vertex with no area left gets H = 0. */
mb_result mb_mesh_mean_curvature(const mb_mesh *mesh, float *h, double *area, mb_error *err);

/* The scale of the curvature signal: the area-weighted 90th percentile of |H| over the vertices,
 * so that the signal's value H / scale is invariant under a uniform scaling of the mesh and 10%
 * of the surface (by area) reaches the ends of the range. 0 when the mesh is flat. */
double mb_curvature_scale(const float *h, const double *area, size_t count);

#ifdef __cplusplus
}
#endif

#endif
