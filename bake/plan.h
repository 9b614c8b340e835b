/* plan.h - resolving the options that do not depend on the meshes, shared by the plan and the
 * bake (internal to bake/). */
#ifndef MB_BAKE_PLAN_H
#define MB_BAKE_PLAN_H

#include "maskbake.h"

/* Fills st's sizes, samples, supersample, padding, tile size, threads, seed, sampler (never
 * MB_SAMPLER_DEFAULT), adaptive AO settings (ao_error, samples_min/max; 0 when off), signals and
 * the back-face and UV wrap rules from opts (defaults filled in); MB_ERR_USAGE naming the first
 * value out of range. Distances are left for the bake, which knows the meshes. */
mb_result mb_bake_resolve_options(const mb_bake_options *opts, mb_bake_stats *st, mb_error *err);

/* The plan of the already resolved options st (no ray estimates: every estimated_rays is 0). */
void mb_bake_plan_of(const mb_bake_stats *st, mb_bake_plan *plan);

#endif
