/* pass_vertex_color.c - the high poly's vertex colours (painted masks) interpolated at each
 * hit; the texel is the mean over its hits (mb_pass_averaging_inputs). No rays. */
#include "bake/pass.h"

static mb_result vertex_color_prepare(const mb_bake_setup *setup, void **data, mb_error *err)
{
    *data = NULL;
    if (!setup->high->colors)
        return mb_error_set(err, MB_ERR_INPUT, "high poly: no vertex colours, which vertex-color needs");
    return MB_OK;
}

static void vertex_color_accumulate(mb_pass_run *run, const mb_pass_texel *texel, const mb_pass_sample *sample)
{
    (void)texel;
    const mb_mesh *high = run->setup->high;
    const uint32_t *t = high->indices + 3 * (size_t)sample->hit->triangle;
    double w[3], v[4] = {0, 0, 0, 0};
    mb_hit_weights(sample->hit, w);
    for (int k = 0; k < 3; ++k)
        for (int c = 0; c < 4; ++c)
            v[c] += w[k] * high->colors[4 * (size_t)t[k] + c];
    mb_pass_mean_add(run, v, 4);
}

static int vertex_color_end(mb_pass_run *run, const mb_pass_texel *texel)
{
    static const mb_signal signals[4] = {MB_SIG_VERTEX_COLOR_R, MB_SIG_VERTEX_COLOR_G, MB_SIG_VERTEX_COLOR_B,
                                         MB_SIG_VERTEX_COLOR_A};
    return mb_pass_mean_end(run, texel, signals, 4);
}

const mb_pass mb_pass_vertex_color = {
    .name = "vertex-color",
    .reads = MB_INPUT_HIGH | MB_INPUT_PROJECTION | MB_INPUT_FOOTPRINT,
    .inputs = mb_pass_averaging_high_inputs,
    .writes = MB_SIGNAL_BIT(MB_SIG_VERTEX_COLOR_R) | MB_SIGNAL_BIT(MB_SIG_VERTEX_COLOR_G) |
              MB_SIGNAL_BIT(MB_SIG_VERTEX_COLOR_B) | MB_SIGNAL_BIT(MB_SIG_VERTEX_COLOR_A),
    .state_size = sizeof(mb_pass_mean),
    .prepare = vertex_color_prepare,
    .begin = mb_pass_mean_begin,
    .accumulate = vertex_color_accumulate,
    .end = vertex_color_end,
};
