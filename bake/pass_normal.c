/* pass_normal.c - the tangent-space normal map: the high poly's shading normal at each hit (its
 * own normal map applied, mb_pass_sample.normal), expressed in the low poly's MikkTSpace frame
 * (bake/tangent_space.c). The texel's vector is the normalised mean over its hits
 * (mb_pass_averaging_inputs: the projection's K x K positions, or the footprint's) of each hit's
 * tangent-space vector times the shading normal's length (1 but where a filtered normal map
 * spreads), stored as m * 0.5 + 0.5; DirectX negates m.y. */
#include "bake/pass.h"

typedef struct normal_state {
    double sum[3];
    uint32_t count;
} normal_state;

static mb_result normal_prepare(const mb_bake_setup *setup, void **data, mb_error *err)
{
    return mb_tangent_frames_make(setup->low, (mb_tangent_frames **)data, err);
}

static void normal_begin(mb_pass_run *run, const mb_pass_texel *texel)
{
    (void)texel;
    normal_state *s = run->state;
    s->sum[0] = s->sum[1] = s->sum[2] = 0;
    s->count = 0;
}

static void normal_accumulate(mb_pass_run *run, const mb_pass_texel *texel, const mb_pass_sample *sample)
{
    (void)texel;
    normal_state *s = run->state;
    const double *n = sample->normal;
    double m[3];
    mb_tangent_space_vector(run->data, sample->low->triangle, sample->low->bary, n, m);
    for (int c = 0; c < 3; ++c)
        s->sum[c] += m[c] * n[3];
    s->count++;
}

static int normal_end(mb_pass_run *run, const mb_pass_texel *texel)
{
    const normal_state *s = run->state;
    static const mb_signal sig[3] = {MB_SIG_NORMAL_X, MB_SIG_NORMAL_Y, MB_SIG_NORMAL_Z};
    static const double flat[3] = {0, 0, 1};
    return mb_pass_put_unit_vector(run, texel, s->sum, s->count, sig, flat,
                                   run->setup->opts->normal_convention == MB_NORMAL_DIRECTX);
}

static uint32_t normal_inputs(const mb_bake_stats *resolved)
{
    return mb_pass_averaging_inputs(MB_INPUT_HIGH | MB_INPUT_PROJECTION | MB_INPUT_LOW, resolved);
}

const mb_pass mb_pass_normal = {
    .name = "normal",
    .reads = MB_INPUT_HIGH | MB_INPUT_PROJECTION | MB_INPUT_LOW | MB_INPUT_FOOTPRINT,
    .inputs = normal_inputs,
    .shading_normal = 1,
    .writes = MB_SIGNAL_BIT(MB_SIG_NORMAL_X) | MB_SIGNAL_BIT(MB_SIG_NORMAL_Y) | MB_SIGNAL_BIT(MB_SIG_NORMAL_Z),
    .state_size = sizeof(normal_state),
    .prepare = normal_prepare,
    .release = mb_tangent_frames_free,
    .begin = normal_begin,
    .accumulate = normal_accumulate,
    .end = normal_end,
};
