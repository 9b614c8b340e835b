/* pass_low_material.c - the low poly's own material factors at each covered sample position:
 * no high poly, no projection, no rays. The texel is the mean over its covered positions. */
#include "bake/pass.h"

static mb_result low_material_prepare(const mb_bake_setup *setup, void **data, mb_error *err)
{
    *data = NULL;
    return mb_pass_check_materials(setup->low, "low poly", "low-material", err);
}

static void low_material_accumulate(mb_pass_run *run, const mb_pass_texel *texel, const mb_pass_sample *sample)
{
    (void)texel;
    const mb_material *m = mb_triangle_material(run->setup->low, sample->low->triangle);
    double v[2] = {m->metallic, m->roughness};
    mb_pass_mean_add(run, v, 2);
}

static int low_material_end(mb_pass_run *run, const mb_pass_texel *texel)
{
    static const mb_signal signals[2] = {MB_SIG_LOW_MATERIAL_METALLIC, MB_SIG_LOW_MATERIAL_ROUGHNESS};
    return mb_pass_mean_end(run, texel, signals, 2);
}

const mb_pass mb_pass_low_material = {
    .name = "low-material",
    .reads = MB_INPUT_LOW,
    .writes = MB_SIGNAL_BIT(MB_SIG_LOW_MATERIAL_METALLIC) | MB_SIGNAL_BIT(MB_SIG_LOW_MATERIAL_ROUGHNESS),
    .state_size = sizeof(mb_pass_mean),
    .prepare = low_material_prepare,
    .begin = mb_pass_mean_begin,
    .accumulate = low_material_accumulate,
    .end = low_material_end,
};
