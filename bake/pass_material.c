/* pass_material.c - the material (metallic, perceptual roughness, base colour) of the high poly
 * at each hit: the hit triangle's factors times its textures' values there, as glTF defines
 * them (factor x texture; base colour linear, decoded from sRGB). The texel is the mean over
 * its hits (mb_pass_averaging_inputs). No rays.
 *
 * Each texture lookup is filtered over the sample's own footprint on the texture
 * (mb_texture_lookup): the texel's UV square, divided among the texel's N sample positions
 * (a square of 1 / sqrt(N) of its side each), carried onto the low poly's surface by the low
 * triangle's UV-to-surface Jacobian, onto the high triangle's plane (orthogonally) and into the
 * texture's UV by the high triangle's surface-to-UV Jacobian. So a texel's positions together
 * cover its footprint once: a texture finer than a position is averaged, not aliased. */
#include "bake/pass.h"

#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

static const mb_signal material_signals[5] = {MB_SIG_MATERIAL_METALLIC, MB_SIG_MATERIAL_ROUGHNESS,
                                              MB_SIG_MATERIAL_BASE_COLOR_R, MB_SIG_MATERIAL_BASE_COLOR_G,
                                              MB_SIG_MATERIAL_BASE_COLOR_B};

struct mb_material_textures {
    const mb_texture_system *textures; /* the high poly's textures (the bake's, setup->textures) */
    unsigned reads;                    /* MB_MATERIAL_READS_* */
    double position_side;              /* 1 / sqrt(sample positions a texel) */
    _Atomic uint64_t failed;           /* lookups whose image could not be read */
    _Atomic int failed_file;           /* the texture file of one of them (1-based) */
};
typedef mb_material_textures material_data;

mb_result mb_pass_check_materials(const mb_mesh *mesh, const char *what, const char *pass, mb_error *err)
{
    if (!mesh->materials || !mesh->triangle_materials || !mesh->material_count)
        return mb_error_set(err, MB_ERR_INPUT, "%s: no materials, which %s needs", what, pass);
    return MB_OK;
}

/* The texture references of material m that `reads` (MB_MATERIAL_READS_*) names, into
 * refs[3] (metallic, roughness, base colour; NULL where none is read). */
static void read_refs(unsigned reads, const mb_material *m, const mb_texture_ref *refs[3])
{
    refs[0] = m->metallic_texture.file && (reads & MB_MATERIAL_READS_METALLIC) ? &m->metallic_texture : NULL;
    refs[1] = m->roughness_texture.file && (reads & MB_MATERIAL_READS_ROUGHNESS) ? &m->roughness_texture : NULL;
    refs[2] = m->base_color_texture.file && (reads & MB_MATERIAL_READS_BASE_COLOR) ? &m->base_color_texture : NULL;
}

mb_result mb_material_textures_open(const mb_bake_setup *setup, unsigned reads, uint32_t positions,
                                    mb_material_textures **out, mb_error *err)
{
    *out = NULL;
    const mb_mesh *high = setup->high;
    int textured = 0;
    for (size_t i = 0; i < high->material_count; ++i) {
        const mb_texture_ref *refs[3];
        read_refs(reads, &high->materials[i], refs);
        for (int k = 0; k < 3; ++k) {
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
    mb_bake_textures *shared = setup->textures;
    if (!shared->system) {
        mb_result r = mb_texture_system_create(high, &shared->owned, err);
        if (r != MB_OK) {
            free(d);
            return r;
        }
        shared->system = shared->owned;
    }
    d->textures = shared->system;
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
    return r != MB_OK ? r
                      : mb_material_textures_open(setup, reads, mb_pass_sample_positions(&mb_pass_material, setup),
                                                  (mb_material_textures **)data, err);
}

/* The low poly's surface per unit of its UV at the sample: dp_du, dp_dv (zero where the UV
 * triangle is degenerate). */
static void low_jacobian(const mb_mesh *low, uint32_t t, double dp_du[3], double dp_dv[3])
{
    const uint32_t *c = low->indices + 3 * (size_t)t;
    const float *uv = low->uvs + 6 * (size_t)t;
    const double d1[2] = {uv[2] - uv[0], uv[3] - uv[1]}, d2[2] = {uv[4] - uv[0], uv[5] - uv[1]};
    const double det = d1[0] * d2[1] - d2[0] * d1[1];
    for (int k = 0; k < 3; ++k) {
        const double p0 = low->positions[3 * c[0] + k];
        const double e1 = low->positions[3 * c[1] + k] - p0, e2 = low->positions[3 * c[2] + k] - p0;
        dp_du[k] = det != 0 ? (e1 * d2[1] - e2 * d1[1]) / det : 0;
        dp_dv[k] = det != 0 ? (e2 * d1[0] - e1 * d2[0]) / det : 0;
    }
}

/* Where a surface vector lands in the high triangle's UV set (its orthogonal projection onto
 * the triangle's plane, in the triangle's edge coordinates, times the UV edges). */
static void to_high_uv(const double f1[3], const double f2[3], const double g[3], const double uv_edges[4],
                       const double v[3], double out[2])
{
    const double b1 = f1[0] * v[0] + f1[1] * v[1] + f1[2] * v[2], b2 = f2[0] * v[0] + f2[1] * v[1] + f2[2] * v[2];
    const double det = g[0] * g[2] - g[1] * g[1];
    const double alpha = det > 0 ? (g[2] * b1 - g[1] * b2) / det : 0, beta = det > 0 ? (g[0] * b2 - g[1] * b1) / det : 0;
    out[0] = alpha * uv_edges[0] + beta * uv_edges[2];
    out[1] = alpha * uv_edges[1] + beta * uv_edges[3];
}

/* The value of ref at the sample's hit, filtered over the sample's footprint, into out[0 .. n). */
static void texture_value(mb_pass_run *run, const material_data *d, const mb_pass_sample *sample,
                          const mb_texture_ref *ref, int n, float *out)
{
    const mb_bake_setup *setup = run->setup;
    const mb_mesh *high = setup->high;
    double dp_du[3], dp_dv[3];
    low_jacobian(setup->low, sample->low->triangle, dp_du, dp_dv);
    const double sx = d->position_side / setup->resolved->width, sy = d->position_side / setup->resolved->height;
    const double a[3] = {dp_du[0] * sx, dp_du[1] * sx, dp_du[2] * sx}, b[3] = {dp_dv[0] * sy, dp_dv[1] * sy,
                                                                                dp_dv[2] * sy};
    const uint32_t t = sample->hit->triangle, *c = high->indices + 3 * (size_t)t;
    double f1[3], f2[3];
    for (int k = 0; k < 3; ++k) {
        const double q0 = high->positions[3 * c[0] + k];
        f1[k] = high->positions[3 * c[1] + k] - q0;
        f2[k] = high->positions[3 * c[2] + k] - q0;
    }
    const double g[3] = {f1[0] * f1[0] + f1[1] * f1[1] + f1[2] * f1[2], f1[0] * f2[0] + f1[1] * f2[1] + f1[2] * f2[2],
                         f2[0] * f2[0] + f2[1] * f2[1] + f2[2] * f2[2]};
    const float *uv = high->texcoords[ref->texcoord] + 6 * (size_t)t;
    const double uv_edges[4] = {uv[2] - uv[0], uv[3] - uv[1], uv[4] - uv[0], uv[5] - uv[1]};
    double w[3], du[2], dv[2];
    mb_hit_weights(sample->hit, w);
    to_high_uv(f1, f2, g, uv_edges, a, du);
    to_high_uv(f1, f2, g, uv_edges, b, dv);
    const double u0 = w[0] * uv[0] + w[1] * uv[2] + w[2] * uv[4], v0 = w[0] * uv[1] + w[1] * uv[3] + w[2] * uv[5];
    static const float identity[6] = {1, 0, 0, 0, 1, 0};
    const float *m = ref->has_transform ? ref->transform : identity;
    const float s = (float)(m[0] * u0 + m[1] * v0 + m[2]), tt = (float)(m[3] * u0 + m[4] * v0 + m[5]);
    if (!mb_texture_lookup(d->textures, ref, s, tt, (float)(m[0] * du[0] + m[1] * du[1]),
                           (float)(m[3] * du[0] + m[4] * du[1]), (float)(m[0] * dv[0] + m[1] * dv[1]),
                           (float)(m[3] * dv[0] + m[4] * dv[1]), n, out)) {
        material_data *md = (material_data *)d;
        atomic_fetch_add_explicit(&md->failed, 1, memory_order_relaxed);
        atomic_store_explicit(&md->failed_file, ref->file, memory_order_relaxed);
    }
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
        const mb_texture_ref *refs[3];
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

static void material_accumulate(mb_pass_run *run, const mb_pass_texel *texel, const mb_pass_sample *sample)
{
    (void)texel;
    double v[5];
    mb_material_values(run, run->data, sample, v);
    mb_pass_mean_add(run, v, 5);
}

static int material_end(mb_pass_run *run, const mb_pass_texel *texel)
{
    return mb_pass_mean_end(run, texel, material_signals, 5);
}

mb_result mb_material_textures_finish(const mb_bake_setup *setup, void *data, const uint8_t *coverage,
                                      const uint8_t *miss, mb_bake_stats *stats, mb_error *err)
{
    (void)coverage, (void)miss, (void)stats;
    material_data *d = data;
    const uint64_t failed = d ? atomic_load(&d->failed) : 0;
    if (!failed)
        return MB_OK;
    return mb_error_set(err, MB_ERR_INPUT, "%s: %llu texture lookups failed: the image could not be read",
                        setup->high->texture_files[atomic_load(&d->failed_file) - 1], (unsigned long long)failed);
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
    .release = mb_material_textures_close,
    .begin = mb_pass_mean_begin,
    .accumulate = material_accumulate,
    .end = material_end,
    .finish = mb_material_textures_finish,
};
