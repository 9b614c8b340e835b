/* pass_bent_normal.c - the bent normal: the mean unoccluded direction of the AO hemisphere, from
 * the AO pass's own rays (MB_INPUT_AO_BENT: the ao pass runs whenever this one does, and traces
 * no ray more for it). For each cosine-distributed AO ray that finds no occluder its direction is
 * summed; the texel's bent normal is that sum normalised over all its sample positions' rays (so
 * on open ground it is the shading normal, up to noise).
 *
 * Tangent space (default): each hit's sample expresses the texel's world bent direction in the
 * low poly's MikkTSpace frame there (bake/tangent_space.c, as the normal map); the texel is the
 * normalised mean of those, stored m * 0.5 + 0.5, DirectX negating m.y. Object space
 * (opts.bent_normal_object): the world direction itself, stored v * 0.5 + 0.5. No rays. */
#include "bake/pass.h"

#include <stddef.h>

typedef struct bent_state {
    double sum[3];
    uint32_t count;
} bent_state;

static const mb_signal bent_signals[3] = {MB_SIG_BENT_NORMAL_X, MB_SIG_BENT_NORMAL_Y, MB_SIG_BENT_NORMAL_Z};

static mb_result bent_prepare(const mb_bake_setup *setup, void **data, mb_error *err)
{
    *data = NULL;
    if (setup->opts->bent_normal_object)
        return MB_OK;
    return mb_tangent_frames_make(setup->low, (mb_tangent_frames **)data, err);
}

static void bent_begin(mb_pass_run *run, const mb_pass_texel *texel)
{
    (void)texel;
    bent_state *s = run->state;
    s->sum[0] = s->sum[1] = s->sum[2] = 0;
    s->count = 0;
}

/* The world direction the ao pass left for this texel. */
static void world_bent(const mb_pass_run *run, size_t texel, double b[3])
{
    for (int c = 0; c < 3; ++c)
        b[c] = run->setup->planes[bent_signals[c]][texel];
}

static void bent_accumulate(mb_pass_run *run, const mb_pass_texel *texel, const mb_pass_sample *sample)
{
    bent_state *s = run->state;
    double b[3], m[3];
    world_bent(run, texel->index, b);
    if (run->data)
        mb_tangent_space_vector(run->data, sample->low->triangle, sample->low->bary, b, m);
    else
        m[0] = b[0], m[1] = b[1], m[2] = b[2];
    for (int c = 0; c < 3; ++c)
        s->sum[c] += m[c];
    s->count++;
}

static int bent_end(mb_pass_run *run, const mb_pass_texel *texel)
{
    const bent_state *s = run->state;
    static const double flat[3] = {0, 0, 1};
    const int flip = run->data && run->setup->opts->normal_convention == MB_NORMAL_DIRECTX;
    return mb_pass_put_unit_vector(run, texel, s->sum, s->count, bent_signals, flat, flip);
}

const mb_pass mb_pass_bent_normal = {
    .name = "bent-normal",
    .reads = MB_INPUT_HIGH | MB_INPUT_PROJECTION | MB_INPUT_AO_BENT | MB_INPUT_LOW,
    .writes = MB_SIGNAL_BIT(MB_SIG_BENT_NORMAL_X) | MB_SIGNAL_BIT(MB_SIG_BENT_NORMAL_Y) |
              MB_SIGNAL_BIT(MB_SIG_BENT_NORMAL_Z),
    /* Estimated by the AO rays: filtered with AO's weights, as a vector, then renormalised. */
    .denoised = MB_SIGNAL_BIT(MB_SIG_BENT_NORMAL_X) | MB_SIGNAL_BIT(MB_SIG_BENT_NORMAL_Y) |
                MB_SIGNAL_BIT(MB_SIG_BENT_NORMAL_Z),
    .denoised_unit_vector = 1,
    .state_size = sizeof(bent_state),
    .prepare = bent_prepare,
    .release = mb_tangent_frames_free,
    .begin = bent_begin,
    .accumulate = bent_accumulate,
    .end = bent_end,
};
