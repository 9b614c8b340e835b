/* pass_projection.c - the shared prerequisite: each covered sample position's hit on the high
 * poly (bake/project.c). The tile loop runs it and hands the hits to the passes that read them,
 * so the entry carries no hooks; it states the cost. */
#include "bake/pass.h"

/* One ray per covered sample position (without a cage it spans both sides of the point). */
static uint64_t projection_rays(const mb_pass_estimate *e)
{
    const int kk = e->resolved->supersample * e->resolved->supersample;
    uint64_t covered = 0;
    for (int j = 0; j < kk; ++j)
        covered += e->covered_by_sub[j];
    return covered;
}

const mb_pass mb_pass_projection = {
    .name = "projection",
    .reads = MB_INPUT_HIGH,
    .provides = MB_INPUT_PROJECTION,
    .traces_rays = 1,
    .estimate_rays = projection_rays,
};
