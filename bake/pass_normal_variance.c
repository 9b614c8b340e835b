/* pass_normal_variance.c - the spread of the high poly's shading normals over each texel's
 * footprint, and the base smoothness with that spread folded in.
 *
 * The footprint is a grid of F x F positions per texel with F = max(K, 4): with --supersample
 * K >= 4 the pass reads the projection's K x K hits; below that it rasterizes and projects its
 * own 4 x 4 grid (raster.h sub-positions at K = 4), so the effect needs no supersampling. Those
 * extra projection rays are this pass's own; they follow the bake's back-face rule (the same
 * projector) and count in its projection and back-face figures like the projection's.
 *
 * From the mean l of the unit shading normals of the footprint's hits (l = 1 when flat), the
 * von Mises-Fisher fit gives kappa = (3l - l^3) / (1 - l^2) and variance 1 / (4 kappa), as HDRP's
 * normal filtering does; the added alpha^2 is min(1, 2 variance), which is the normal-variance
 * signal. Variances add: alpha'^2 = min(1, base alpha^2 + added), with HDRP's conventions
 * perceptual roughness = 1 - smoothness and alpha = perceptual roughness^2, so
 * filtered-smoothness = 1 - (alpha'^2)^(1/4). The base alpha^2 is the mean over the hits of each
 * hit's base (opts.base_smoothness, else 1 - its material roughness, else 0.5), accumulated as
 * deviations from the first one, so equal bases give exactly that base back (a flat high poly
 * gives the base smoothness bit for bit). */
#include "bake/pass.h"

#include <math.h>
#include <stdlib.h>

#define FOOTPRINT 4

typedef struct nv_scratch {
    int tile_w;
    mb_texel_sample samples[]; /* the tile's FOOTPRINT^2 positions per texel (raster.h order) */
} nv_scratch;

typedef struct nv_state {
    double normal[3];
    double first_alpha2, deviation; /* base alpha^2 of the first hit, sum of the others' minus it */
    uint32_t count;
} nv_state;

static int own_footprint(const mb_bake_stats *resolved) { return resolved->supersample < FOOTPRINT; }

static uint32_t nv_inputs(const mb_bake_stats *resolved)
{
    return own_footprint(resolved) ? MB_INPUT_HIGH : MB_INPUT_HIGH | MB_INPUT_PROJECTION;
}

static double alpha2_of_smoothness(double smoothness)
{
    double perceptual = 1.0 - smoothness, alpha = perceptual * perceptual;
    return alpha * alpha;
}

static size_t nv_scratch_size(const mb_bake_setup *setup, int tile_w, int tile_h)
{
    if (!own_footprint(setup->resolved))
        return 0;
    return sizeof(nv_scratch) + (size_t)tile_w * (size_t)tile_h * FOOTPRINT * FOOTPRINT * sizeof(mb_texel_sample);
}

static void nv_tile_begin(mb_pass_run *run, const mb_pass_tile *tile)
{
    if (!own_footprint(run->setup->resolved))
        return;
    nv_scratch *s = run->scratch;
    mb_raster_tile_stats rs;
    s->tile_w = tile->w;
    mb_raster_tile(run->setup->low, run->setup->bins, tile->index, FOOTPRINT, s->samples, &rs);
}

static void nv_add(const mb_bake_setup *setup, nv_state *s, const mb_surface_hit *hit)
{
    const mb_bake_options *o = setup->opts;
    double alpha2;
    if (o->has_base_smoothness) {
        alpha2 = alpha2_of_smoothness(o->base_smoothness);
    } else {
        const mb_material *m = mb_triangle_material(setup->high, hit->triangle);
        double rough = m ? (m->roughness < 0 ? 0 : m->roughness > 1 ? 1 : m->roughness) : 0.5;
        alpha2 = alpha2_of_smoothness(1.0 - rough);
    }
    for (int c = 0; c < 3; ++c)
        s->normal[c] += hit->shading_normal[c];
    if (s->count == 0)
        s->first_alpha2 = alpha2;
    else
        s->deviation += alpha2 - s->first_alpha2;
    s->count++;
}

static void nv_begin(mb_pass_run *run, const mb_pass_texel *texel)
{
    nv_state *s = run->state;
    *s = (nv_state){{0, 0, 0}, 0, 0, 0};
    if (!own_footprint(run->setup->resolved))
        return;
    const nv_scratch *sc = run->scratch;
    const mb_texel_sample *sub =
        sc->samples + ((size_t)texel->ty * (size_t)sc->tile_w + (size_t)texel->tx) * FOOTPRINT * FOOTPRINT;
    for (int j = 0; j < FOOTPRINT * FOOTPRINT; ++j) {
        mb_surface_hit hit;
        if (sub[j].triangle != MB_NO_TRIANGLE &&
            mb_project_sample_tallied(run->setup->projector, &sub[j], &hit, &run->rays, &run->projections))
            nv_add(run->setup, s, &hit);
    }
}

static void nv_accumulate(mb_pass_run *run, const mb_pass_texel *texel, const mb_pass_sample *sample)
{
    (void)texel;
    if (!own_footprint(run->setup->resolved))
        nv_add(run->setup, run->state, sample->hit);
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

static int nv_end(mb_pass_run *run, const mb_pass_texel *texel)
{
    const nv_state *s = run->state;
    const mb_bake_options *o = run->setup->opts;
    float variance = 0.0f, smoothness = o->has_base_smoothness ? o->base_smoothness : 0.5f;
    if (s->count) {
        double l = sqrt(s->normal[0] * s->normal[0] + s->normal[1] * s->normal[1] + s->normal[2] * s->normal[2]) /
                   s->count;
        filter_smoothness(l, s->first_alpha2 + s->deviation / s->count, &variance, &smoothness);
    }
    mb_pass_put(run->setup, MB_SIG_NORMAL_VARIANCE, texel->index, variance);
    mb_pass_put(run->setup, MB_SIG_FILTERED_SMOOTHNESS, texel->index, smoothness);
    return s->count > 0;
}

/* With its own footprint: the projection's rays for every covered footprint position. */
static uint64_t nv_rays(const mb_pass_estimate *e)
{
    if (!own_footprint(e->resolved))
        return 0;
    return mb_pass_estimate_covered(e, FOOTPRINT);
}

const mb_pass mb_pass_normal_variance = {
    .name = "normal-variance",
    .reads = MB_INPUT_HIGH | MB_INPUT_PROJECTION,
    .inputs = nv_inputs,
    .traces_rays = 1,
    .writes = MB_SIGNAL_BIT(MB_SIG_NORMAL_VARIANCE) | MB_SIGNAL_BIT(MB_SIG_FILTERED_SMOOTHNESS),
    .state_size = sizeof(nv_state),
    .scratch_size = nv_scratch_size,
    .tile_begin = nv_tile_begin,
    .begin = nv_begin,
    .accumulate = nv_accumulate,
    .end = nv_end,
    .estimate_rays = nv_rays,
};
