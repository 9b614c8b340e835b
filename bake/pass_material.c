/* pass_material.c - the material (metallic, perceptual roughness, base colour, occlusion) of the
 * high poly at each hit: the hit triangle's factors times its textures' values there, as glTF
 * defines them (factor x texture; base colour linear, decoded from sRGB; occlusion the
 * occlusionTexture's R as 1 + strength (R - 1), 1 without it). The texel is the mean over
 * its hits (mb_pass_averaging_inputs); its desaturated base colour is the Rec.709 luminance of
 * that mean colour, sRGB-encoded (what an albedo image's grey stores, which is what HDRP's
 * detail map reads in R). No rays. Each texture lookup is filtered over the
 * sample's own footprint on the texture (hit_texture.c). */
#include "bake/pass.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const mb_signal material_signals[6] = {MB_SIG_MATERIAL_METALLIC, MB_SIG_MATERIAL_ROUGHNESS,
                                              MB_SIG_MATERIAL_BASE_COLOR_R, MB_SIG_MATERIAL_BASE_COLOR_G,
                                              MB_SIG_MATERIAL_BASE_COLOR_B, MB_SIG_MATERIAL_OCCLUSION};

struct mb_material_textures {
    mb_hit_textures lookups;           /* the high poly's textures (the bake's, setup->textures) */
    unsigned reads;                    /* MB_MATERIAL_READS_* */
    double position_side;              /* 1 / sqrt(sample positions a texel) */
};
typedef mb_material_textures material_data;

mb_result mb_pass_check_materials(const mb_mesh *mesh, const char *what, const char *pass, mb_error *err)
{
    if (!mesh->materials || !mesh->triangle_materials || !mesh->material_count)
        return mb_error_set(err, MB_ERR_INPUT, "%s: no materials, which %s needs", what, pass);
    return MB_OK;
}

/* The texture references of material m that `reads` (MB_MATERIAL_READS_*) names, into
 * refs[4] (metallic, roughness, base colour, occlusion; NULL where none is read). */
static void read_refs(unsigned reads, const mb_material *m, const mb_texture_ref *refs[4])
{
    refs[0] = m->metallic_texture.file && (reads & MB_MATERIAL_READS_METALLIC) ? &m->metallic_texture : NULL;
    refs[1] = m->roughness_texture.file && (reads & MB_MATERIAL_READS_ROUGHNESS) ? &m->roughness_texture : NULL;
    refs[2] = m->base_color_texture.file && (reads & MB_MATERIAL_READS_BASE_COLOR) ? &m->base_color_texture : NULL;
    refs[3] = m->occlusion_texture.file && (reads & MB_MATERIAL_READS_OCCLUSION) ? &m->occlusion_texture : NULL;
}

mb_result mb_material_textures_open(const mb_bake_setup *setup, unsigned reads, uint32_t positions,
                                    mb_material_textures **out, mb_error *err)
{
    *out = NULL;
    const mb_mesh *high = setup->high;
    int textured = 0;
    for (size_t i = 0; i < high->material_count; ++i) {
        const mb_texture_ref *refs[4];
        read_refs(reads, &high->materials[i], refs);
        for (int k = 0; k < 4; ++k) {
            if (!refs[k])
                continue;
            textured = 1;
            if (!high->texcoords[refs[k]->texcoord])
                return mb_error_set(err, MB_ERR_USAGE, "high poly: material '%s' has a texture on TEXCOORD_%d, which "
                                    "the mesh was loaded without (mb_load_options.texture_uvs)",
                                    high->materials[i].name, refs[k]->texcoord);
        }
    }
    if (!textured || !high->texture_file_count)
        return MB_OK;
    material_data *d = calloc(1, sizeof *d);
    if (!d)
        return mb_error_set(err, MB_ERR_NOMEM, "material: out of memory");
    d->reads = reads;
    d->position_side = 1.0 / sqrt(positions ? (double)positions : 1.0);
    mb_result r = mb_hit_textures_open(setup, &d->lookups, err);
    for (size_t i = 0; r == MB_OK && i < high->material_count; ++i) {
        const mb_texture_ref *refs[4];
        read_refs(reads, &high->materials[i], refs);
        for (int k = 0; k < 4 && r == MB_OK; ++k)
            if (refs[k])
                r = mb_hit_textures_reserve(setup, refs[k], err);
    }
    if (r != MB_OK) {
        free(d);
        return r;
    }
    *out = d;
    return MB_OK;
}

void mb_material_textures_close(void *textures)
{
    free(textures); /* the texture system is the bake's */
}

uint32_t mb_pass_sample_positions(const mb_pass *pass, const mb_bake_setup *setup)
{
    return mb_pass_inputs(pass, setup->resolved) & MB_INPUT_FOOTPRINT
               ? setup->footprint->count
               : (uint32_t)(setup->resolved->supersample * setup->resolved->supersample);
}

static mb_result material_prepare(const mb_bake_setup *setup, void **data, mb_error *err)
{
    *data = NULL;
    mb_result r = mb_pass_check_materials(setup->high, "high poly", "material", err);
    unsigned reads = 0;
    for (int i = 0; i < 5; ++i)
        if (setup->planes[material_signals[i]])
            reads |= i == 0 ? MB_MATERIAL_READS_METALLIC : i == 1 ? MB_MATERIAL_READS_ROUGHNESS : MB_MATERIAL_READS_BASE_COLOR;
    if (setup->planes[MB_SIG_MATERIAL_BASE_COLOR_DESATURATED])
        reads |= MB_MATERIAL_READS_BASE_COLOR;
    if (setup->planes[MB_SIG_MATERIAL_OCCLUSION])
        reads |= MB_MATERIAL_READS_OCCLUSION;
    return r != MB_OK ? r
                      : mb_material_textures_open(setup, reads, mb_pass_sample_positions(&mb_pass_material, setup),
                                                  (mb_material_textures **)data, err);
}

/* The value of ref at the sample's hit, filtered over the sample's footprint, into out[0 .. n). */
static void texture_value(const mb_pass_run *run, const material_data *d, const mb_pass_sample *sample,
                          const mb_texture_ref *ref, int n, float *out)
{
    mb_hit_texture_value(run->setup, (mb_hit_textures *)&d->lookups, d->position_side, sample->low, sample->hit, ref,
                         n, out);
}

/* Nonzero when a and b read the same image the same way but for their channel. */
static int same_lookup(const mb_texture_ref *a, const mb_texture_ref *b)
{
    mb_texture_ref x = *a;
    x.channel = b->channel;
    return !memcmp(&x, b, sizeof x);
}

void mb_material_values(mb_pass_run *run, const mb_material_textures *d, const mb_pass_sample *sample, double v[5])
{
    const mb_material *m = mb_triangle_material(run->setup->high, sample->hit->triangle);
    v[0] = m->metallic, v[1] = m->roughness;
    v[2] = m->base_color[0], v[3] = m->base_color[1], v[4] = m->base_color[2];
    if (d) {
        const mb_texture_ref *refs[4];
        read_refs(d->reads, m, refs);
        float got[4];
        if (refs[0] && refs[1] && refs[0]->channel == refs[1]->channel + 1 && same_lookup(refs[0], refs[1])) {
            texture_value(run, d, sample, refs[1], 2, got); /* glTF's G roughness and B metallic in one lookup */
            v[1] *= got[0], v[0] *= got[1];
        } else {
            for (int k = 0; k < 2; ++k)
                if (refs[k]) {
                    texture_value(run, d, sample, refs[k], 1, got);
                    v[k] *= got[0];
                }
        }
        if (refs[2]) {
            texture_value(run, d, sample, refs[2], 3, got);
            for (int k = 0; k < 3; ++k)
                v[2 + k] *= got[k];
        }
    }
}

/* The occlusion the material at the sample's hit bakes in: 1 + strength (R - 1) of its occlusion
 * texture there (glTF's lerp(1, R, strength)), 1 without one or when it is not read. */
static double occlusion_value(const mb_pass_run *run, const material_data *d, const mb_pass_sample *sample)
{
    const mb_material *m = mb_triangle_material(run->setup->high, sample->hit->triangle);
    if (!d || !(d->reads & MB_MATERIAL_READS_OCCLUSION) || !m->occlusion_texture.file)
        return 1.0;
    float r;
    texture_value(run, d, sample, &m->occlusion_texture, 1, &r);
    return 1.0 + (double)m->occlusion_strength * ((double)r - 1.0);
}

static void material_accumulate(mb_pass_run *run, const mb_pass_texel *texel, const mb_pass_sample *sample)
{
    (void)texel;
    double v[6];
    mb_material_values(run, run->data, sample, v);
    v[5] = occlusion_value(run, run->data, sample);
    mb_pass_mean_add(run, v, 6);
}

/* The sRGB encoding of linear c in [0, 1]. */
static double srgb_of_linear(double c)
{
    c = c > 0 ? (c < 1 ? c : 1) : 0;
    return c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1.0 / 2.4) - 0.055;
}

static int material_end(mb_pass_run *run, const mb_pass_texel *texel)
{
    const mb_pass_mean *m = run->state;
    if (m->count) {
        const double n = m->count, luminance = (0.2126 * m->sum[2] + 0.7152 * m->sum[3] + 0.0722 * m->sum[4]) / n;
        mb_pass_put(run->setup, MB_SIG_MATERIAL_BASE_COLOR_DESATURATED, texel->index, (float)srgb_of_linear(luminance));
    } else {
        mb_pass_put(run->setup, MB_SIG_MATERIAL_BASE_COLOR_DESATURATED, texel->index,
                    mb_signal_neutral(MB_SIG_MATERIAL_BASE_COLOR_DESATURATED));
    }
    return mb_pass_mean_end(run, texel, material_signals, 6);
}

mb_result mb_material_textures_finish(const mb_bake_setup *setup, void *data, const uint8_t *coverage,
                                      const uint8_t *miss, mb_bake_stats *stats, mb_error *err)
{
    (void)coverage, (void)miss, (void)stats;
    material_data *d = data;
    return mb_hit_textures_finish(setup, d ? &d->lookups : NULL, err);
}

const mb_pass mb_pass_material = {
    .name = "material",
    .reads = MB_INPUT_HIGH | MB_INPUT_PROJECTION | MB_INPUT_FOOTPRINT,
    .inputs = mb_pass_averaging_high_inputs,
    .reads_textures = 1,
    .writes = MB_SIGNAL_BIT(MB_SIG_MATERIAL_METALLIC) | MB_SIGNAL_BIT(MB_SIG_MATERIAL_ROUGHNESS) |
              MB_SIGNAL_BIT(MB_SIG_MATERIAL_BASE_COLOR_R) | MB_SIGNAL_BIT(MB_SIG_MATERIAL_BASE_COLOR_G) |
              MB_SIGNAL_BIT(MB_SIG_MATERIAL_BASE_COLOR_B) | MB_SIGNAL_BIT(MB_SIG_MATERIAL_BASE_COLOR_DESATURATED) |
              MB_SIGNAL_BIT(MB_SIG_MATERIAL_OCCLUSION),
    .state_size = sizeof(mb_pass_mean),
    .prepare = material_prepare,
    .release = mb_material_textures_close,
    .begin = mb_pass_mean_begin,
    .accumulate = material_accumulate,
    .end = material_end,
    .finish = mb_material_textures_finish,
};
