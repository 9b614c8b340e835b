/* pass_position.c - the position map: each hit in the high poly's object frame, mapped per axis
 * from the bake's position range (stats.position_min .. position_max: the high poly's bounds, an
 * axis without extent given the largest extent around its value, so a flat part reads 0.5) to
 * [0, 1]; the texel is the mean over its hits, in double. No rays. */
#include "bake/pass.h"

static void position_accumulate(mb_pass_run *run, const mb_pass_texel *texel, const mb_pass_sample *sample)
{
    (void)texel;
    const mb_bake_stats *st = run->setup->resolved;
    double p[3];
    mb_hit_world_position(run->setup->projector->scene, sample->hit, p);
    for (int c = 0; c < 3; ++c)
        p[c] = (p[c] - st->position_min[c]) / (st->position_max[c] - st->position_min[c]);
    mb_pass_mean_add(run, p, 3);
}

static int position_end(mb_pass_run *run, const mb_pass_texel *texel)
{
    static const mb_signal sig[3] = {MB_SIG_POSITION_X, MB_SIG_POSITION_Y, MB_SIG_POSITION_Z};
    return mb_pass_mean_end(run, texel, sig, 3);
}

const mb_pass mb_pass_position = {
    .name = "position",
    .reads = MB_INPUT_HIGH | MB_INPUT_PROJECTION | MB_INPUT_FOOTPRINT,
    .inputs = mb_pass_averaging_high_inputs,
    .writes = MB_SIGNAL_BIT(MB_SIG_POSITION_X) | MB_SIGNAL_BIT(MB_SIG_POSITION_Y) | MB_SIGNAL_BIT(MB_SIG_POSITION_Z),
    .state_size = sizeof(mb_pass_mean),
    .begin = mb_pass_mean_begin,
    .accumulate = position_accumulate,
    .end = position_end,
};
