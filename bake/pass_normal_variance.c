/* pass_normal_variance.c - the spread of the high poly's shading normals over each texel's
 * footprint, and the base smoothness with that spread folded in.
 *
 * The pass reads the texel footprint (footprint.h): the unit shading normals at the hits of the
 * texel's footprint positions (the high poly's normal map applied, mb_pass_sample.normal: where
 * the filtered map spreads, its mean normal, shorter than 1), whose mean estimates the texel's
 * mean normal, the integral of the unit normal over the footprint divided by its area. No rays of its own: the footprint's are
 * counted under the footprint.
 *
 * From the length l of the mean unit shading normal (estimated from the footprint's hits without
 * the upward bias of the plain mean's length, mb_footprint_mean_length; l = 1 when flat), the
 * von Mises-Fisher fit gives kappa = (3l - l^3) / (1 - l^2) and variance 1 / (4 kappa), as HDRP's
 * normal filtering does; the added alpha^2 is min(1, 2 variance), which is the normal-variance
 * signal. Variances add: alpha'^2 = min(1, base alpha^2 + added), with HDRP's conventions
 * perceptual roughness = 1 - smoothness and alpha = perceptual roughness^2, so
 * filtered-smoothness = 1 - (alpha'^2)^(1/4). The base alpha^2 is the mean over the hits of each
 * hit's base (opts.base_smoothness, else 1 - its material roughness there, the roughness
 * texture's value included (mb_material_values), else 0.5), accumulated as
 * deviations from the first one, so equal bases give exactly that base back (a flat high poly
 * gives the base smoothness bit for bit). */
#include "bake/pass.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct nv_state {
    double normal[3], norm2;        /* sum of the unit normals, sum of their squared lengths */
    double half[3][3];              /* their sums over the first halves of the texel's first
                                       positions and of the two refined counts (footprint.h) */
    uint32_t half_count[3];
    uint32_t last;                  /* the largest position index seen */
    double first_alpha2, deviation; /* base alpha^2 of the first hit, sum of the others' minus it */
    uint32_t count;
} nv_state;

static double alpha2_of_smoothness(double smoothness)
{
    double perceptual = 1.0 - smoothness, alpha = perceptual * perceptual;
    return alpha * alpha;
}

/* The roughness textures the base reads (none with a given base smoothness). */
static mb_result nv_prepare(const mb_bake_setup *setup, void **data, mb_error *err)
{
    *data = NULL;
    if (setup->opts->has_base_smoothness || !mb_triangle_material(setup->high, 0))
        return MB_OK;
    return mb_material_textures_open(setup, MB_MATERIAL_READS_ROUGHNESS,
                                     mb_pass_sample_positions(&mb_pass_normal_variance, setup),
                                     (mb_material_textures **)data, err);
}

static void nv_add(mb_pass_run *run, nv_state *s, const mb_pass_sample *sample)
{
    const mb_bake_options *o = run->setup->opts;
    const mb_surface_hit *hit = sample->hit;
    double alpha2;
    if (o->has_base_smoothness) {
        alpha2 = alpha2_of_smoothness(o->base_smoothness);
    } else if (mb_triangle_material(run->setup->high, hit->triangle)) {
        double v[5];
        mb_material_values(run, run->data, sample, v);
        const double rough = v[1] < 0 ? 0 : v[1] > 1 ? 1 : v[1];
        alpha2 = alpha2_of_smoothness(1.0 - rough);
    } else {
        alpha2 = alpha2_of_smoothness(0.5);
    }
    const double *n = sample->normal; /* the normal map applied; n[3] exactly 1 without one */
    const mb_footprint *f = run->setup->footprint;
    const int first[3] = {sample->sub < f->count / 2, sample->sub < MB_FOOTPRINT_SHIFTED / 2,
                          sample->sub < f->refined / 2};
    for (int c = 0; c < 3; ++c) {
        const double v = n[c] * n[3];
        s->normal[c] += v;
        s->norm2 += v * v;
        for (int h = 0; h < 3; ++h)
            s->half[h][c] += first[h] ? v : 0.0;
    }
    for (int h = 0; h < 3; ++h)
        s->half_count[h] += (uint32_t)first[h];
    s->last = sample->sub > s->last ? sample->sub : s->last;
    if (s->count == 0)
        s->first_alpha2 = alpha2;
    else
        s->deviation += alpha2 - s->first_alpha2;
    s->count++;
}

static void nv_begin(mb_pass_run *run, const mb_pass_texel *texel)
{
    (void)texel;
    nv_state *s = run->state;
    memset(s, 0, sizeof *s);
}

static void nv_accumulate(mb_pass_run *run, const mb_pass_texel *texel, const mb_pass_sample *sample)
{
    (void)texel;
    nv_add(run, run->state, sample);
}

/* The added alpha^2 (normal-variance) and the filtered smoothness for mean normal length l. */
static void filter_smoothness(double l, double base_alpha2, float *variance, float *smoothness)
{
    double added = 0;
    if (!(l >= 1.0)) {
        /* variance = 1 / (4 kappa), kappa = (3l - l^3) / (1 - l^2); no spread left to fit at l <= 0 */
        double v = l > 0 ? (1.0 - l * l) / (4.0 * (3.0 * l - l * l * l)) : INFINITY;
        added = 2.0 * v < 1.0 ? 2.0 * v : 1.0;
    }
    double a2 = base_alpha2 + added;
    a2 = a2 < 1.0 ? a2 : 1.0;
    *variance = (float)added;
    *smoothness = (float)(1.0 - sqrt(sqrt(a2)));
}

/* l from the texel's positions, split into halves at the middle of the positions it took
 * (its first ones, or one of the refined counts). */
static double nv_length(const mb_pass_run *run, const nv_state *s)
{
    const int h = s->last < run->setup->footprint->count ? 0 : s->last < MB_FOOTPRINT_SHIFTED ? 1 : 2;
    return mb_footprint_mean_length(s->normal, s->norm2, s->count, s->half[h], s->half_count[h]);
}

/* Refine (pass.h), from the texel's first positions: all the refined ones where their normals
 * spread (the mean length under 1 - MB_FOOTPRINT_REFINE_SPREAD); MB_FOOTPRINT_SHIFTED where
 * they do not but the smoothness moves more than MB_FOOTPRINT_REFINE_SHIFT from the base. */
static uint32_t nv_refine(mb_pass_run *run, const mb_pass_texel *texel)
{
    (void)texel;
    const nv_state *s = run->state;
    if (s->count < 2)
        return 0;
    const double l = nv_length(run, s), base = s->first_alpha2 + s->deviation / s->count;
    if (l < 1.0 - MB_FOOTPRINT_REFINE_SPREAD)
        return run->setup->footprint->refined;
    float variance, moved, flat;
    filter_smoothness(l, base, &variance, &moved);
    filter_smoothness(1.0, base, &variance, &flat);
    return flat - moved > MB_FOOTPRINT_REFINE_SHIFT ? MB_FOOTPRINT_SHIFTED : 0;
}

static int nv_end(mb_pass_run *run, const mb_pass_texel *texel)
{
    const nv_state *s = run->state;
    const mb_bake_options *o = run->setup->opts;
    float variance = 0.0f, smoothness = o->has_base_smoothness ? o->base_smoothness : 0.5f;
    if (s->count)
        filter_smoothness(nv_length(run, s), s->first_alpha2 + s->deviation / s->count, &variance, &smoothness);
    mb_pass_put(run->setup, MB_SIG_NORMAL_VARIANCE, texel->index, variance);
    mb_pass_put(run->setup, MB_SIG_FILTERED_SMOOTHNESS, texel->index, smoothness);
    return s->count > 0;
}

const mb_pass mb_pass_normal_variance = {
    .name = "normal-variance",
    .reads = MB_INPUT_HIGH | MB_INPUT_FOOTPRINT,
    .shading_normal = 1,
    .writes = MB_SIGNAL_BIT(MB_SIG_NORMAL_VARIANCE) | MB_SIGNAL_BIT(MB_SIG_FILTERED_SMOOTHNESS),
    .state_size = sizeof(nv_state),
    .prepare = nv_prepare,
    .release = mb_material_textures_close,
    .finish = mb_material_textures_finish,
    .begin = nv_begin,
    .accumulate = nv_accumulate,
    .end = nv_end,
    .refine = nv_refine,
};
