/* pass_footprint.c - the texel footprint (bake/footprint.h): each texel's footprint positions
 * and their hits on the high poly, the input of every pass that averages over the texel. The
 * tile loop rasterizes and projects them once and hands the hits to every pass that reads
 * them, so the entry carries no hooks; it states the cost, and its rays are counted here only. */
#include "bake/pass.h"

/* One projection ray per covered footprint position. */
static uint64_t footprint_rays(const mb_pass_estimate *e) { return mb_pass_estimate_footprint(e); }

const mb_pass mb_pass_footprint = {
    .name = "footprint",
    .reads = MB_INPUT_HIGH,
    .provides = MB_INPUT_FOOTPRINT,
    .traces_rays = 1,
    .estimate_rays = footprint_rays,
};
