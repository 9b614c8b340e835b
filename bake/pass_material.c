/* pass_material.c - the material factors (metallic, perceptual roughness, base colour) of the
 * high-poly triangle each hit lies on; the texel is the mean over its hits
 * (mb_pass_averaging_inputs). No rays. */
#include "bake/pass.h"

static const mb_signal material_signals[5] = {MB_SIG_MATERIAL_METALLIC, MB_SIG_MATERIAL_ROUGHNESS,
                                              MB_SIG_MATERIAL_BASE_COLOR_R, MB_SIG_MATERIAL_BASE_COLOR_G,
                                              MB_SIG_MATERIAL_BASE_COLOR_B};

mb_result mb_pass_check_materials(const mb_mesh *mesh, const char *what, const char *pass, mb_error *err)
{
    if (!mesh->materials || !mesh->triangle_materials || !mesh->material_count)
        return mb_error_set(err, MB_ERR_INPUT, "%s: no materials, which %s needs", what, pass);
    return MB_OK;
}

static mb_result material_prepare(const mb_bake_setup *setup, void **data, mb_error *err)
{
    *data = NULL;
    return mb_pass_check_materials(setup->high, "high poly", "material", err);
}

static void material_accumulate(mb_pass_run *run, const mb_pass_texel *texel, const mb_pass_sample *sample)
{
    (void)texel;
    const mb_material *m = mb_triangle_material(run->setup->high, sample->hit->triangle);
    double v[5] = {m->metallic, m->roughness, m->base_color[0], m->base_color[1], m->base_color[2]};
    mb_pass_mean_add(run, v, 5);
}

static int material_end(mb_pass_run *run, const mb_pass_texel *texel)
{
    return mb_pass_mean_end(run, texel, material_signals, 5);
}

const mb_pass mb_pass_material = {
    .name = "material",
    .reads = MB_INPUT_HIGH | MB_INPUT_PROJECTION | MB_INPUT_FOOTPRINT,
    .inputs = mb_pass_averaging_high_inputs,
    .writes = MB_SIGNAL_BIT(MB_SIG_MATERIAL_METALLIC) | MB_SIGNAL_BIT(MB_SIG_MATERIAL_ROUGHNESS) |
              MB_SIGNAL_BIT(MB_SIG_MATERIAL_BASE_COLOR_R) | MB_SIGNAL_BIT(MB_SIG_MATERIAL_BASE_COLOR_G) |
              MB_SIGNAL_BIT(MB_SIG_MATERIAL_BASE_COLOR_B),
    .state_size = sizeof(mb_pass_mean),
    .prepare = material_prepare,
    .begin = mb_pass_mean_begin,
    .accumulate = material_accumulate,
    .end = material_end,
};
