/* pass_object_normal.c - the object-space normal map: the high poly's shading normal at each hit,
 * its own normal map applied (mb_pass_sample.normal, as the tangent-space normal reads it), in
 * its own frame (the scene's frame differs from it by a uniform scale, so directions are the
 * same); the texel is the normalised mean over its hits of each normal times its length (1 but
 * where a filtered normal map spreads), stored v * 0.5 + 0.5. No rays. */
#include "bake/pass.h"

static void object_normal_accumulate(mb_pass_run *run, const mb_pass_texel *texel, const mb_pass_sample *sample)
{
    (void)texel;
    const double *n = sample->normal;
    const double v[3] = {n[0] * n[3], n[1] * n[3], n[2] * n[3]};
    mb_pass_mean_add(run, v, 3);
}

static int object_normal_end(mb_pass_run *run, const mb_pass_texel *texel)
{
    static const mb_signal sig[3] = {MB_SIG_OBJECT_NORMAL_X, MB_SIG_OBJECT_NORMAL_Y, MB_SIG_OBJECT_NORMAL_Z};
    static const double none[3] = {0, 0, 0};
    const mb_pass_mean *m = run->state;
    return mb_pass_put_unit_vector(run, texel, m->sum, m->count, sig, none, 0);
}

const mb_pass mb_pass_object_normal = {
    .name = "object-normal",
    .reads = MB_INPUT_HIGH | MB_INPUT_PROJECTION | MB_INPUT_FOOTPRINT,
    .inputs = mb_pass_averaging_high_inputs,
    .shading_normal = 1,
    .writes = MB_SIGNAL_BIT(MB_SIG_OBJECT_NORMAL_X) | MB_SIGNAL_BIT(MB_SIG_OBJECT_NORMAL_Y) |
              MB_SIGNAL_BIT(MB_SIG_OBJECT_NORMAL_Z),
    .state_size = sizeof(mb_pass_mean),
    .begin = mb_pass_mean_begin,
    .accumulate = object_normal_accumulate,
    .end = object_normal_end,
};
