/* pass_thickness.c - thickness: how far the high poly reaches behind each hit. From the hit,
 * rays go into the surface, cosine-distributed about the inverted shading normal (reflected to
 * the inner side of the triangle as AO's are to the outer, mb_ao_direction on the inverted hit),
 * and each finds the first high-poly surface within the thickness distance D (the far side);
 * a ray that finds none counts D. The texel is the mean of min(distance, D) / D over its rays.
 *
 * What it measures: for cosine-distributed chords through a convex body the mean length is
 * 4 V / S (Cauchy), so a sphere of radius R reads 4R/3 (with D >= 2R); an infinite slab of
 * thickness t, whose chords are t / cos(theta), reads 2t - t^2 / D (D >= t: the rays beyond
 * cos(theta) < t / D count D). D is scale-free by default (10% of the high poly's diagonal) and
 * recorded (stats.thickness_distance), so value * D is scene units.
 *
 * Rays: `samples` per texel, spread over the sub-positions as AO's fixed count is, at the same
 * sampler points (mb_sampler_points keyed by the texel), traced with rtcIntersect1 one by one;
 * counted as rays_thickness. Only the high poly is hit (not the floor).
 *
 * Denoising: its features (a rib behind a flat face) are invisible to the hits' normals and
 * positions and to the AO, so --denoise filters it by its own values (MB_DENOISE_BY_OWN): each
 * texel reports the variance of its mean, its chords' sample variance over their count, from the
 * sum of squares kept beside the sum. */
#include "bake/pass.h"

#include <stdlib.h>

typedef struct thickness_data {
    uint32_t samples, kk, total;
    float distance;              /* D in the scene's frame */
    uint32_t first[];            /* kk entries: index of sub-position j's first ray */
} thickness_data;

typedef struct thickness_state {
    double sum, sum2;            /* of min(distance, D) / D and of its square */
    uint32_t rays;
} thickness_state;

static mb_result thickness_prepare(const mb_bake_setup *setup, void **data, mb_error *err)
{
    const mb_bake_stats *st = setup->resolved;
    const uint32_t kk = (uint32_t)(st->supersample * st->supersample);
    if (st->ao_error > 0)
        return mb_error_set(err, MB_ERR_USAGE, "thickness: not with adaptive AO (--ao-error); give a fixed --samples");
    thickness_data *d = malloc(sizeof *d + kk * sizeof d->first[0]);
    if (!d)
        return mb_error_set(err, MB_ERR_NOMEM, "thickness: out of memory");
    d->samples = (uint32_t)st->samples;
    d->kk = kk;
    d->total = mb_rays_first_of_subs(d->samples, kk, d->first);
    d->distance = mb_scene_local_distance(setup->projector->scene, st->thickness_distance);
    *data = d;
    return MB_OK;
}

static void thickness_begin(mb_pass_run *run, const mb_pass_texel *texel)
{
    (void)texel;
    thickness_state *s = run->state;
    s->sum = 0;
    s->sum2 = 0;
    s->rays = 0;
}

enum { THICKNESS_POINTS = 64 };

static void thickness_accumulate(mb_pass_run *run, const mb_pass_texel *texel, const mb_pass_sample *sample)
{
    const thickness_data *d = run->data;
    thickness_state *s = run->state;
    const mb_scene *scene = run->setup->projector->scene;
    const mb_sampler *sampler = run->setup->tracer->sampler;
    mb_surface_hit inward = *sample->hit;
    for (int c = 0; c < 3; ++c) {
        inward.shading_normal[c] = -inward.shading_normal[c];
        inward.geometric_normal[c] = -inward.geometric_normal[c];
    }
    float tangent[3], bitangent[3], org[3];
    mb_orthonormal_basis(inward.shading_normal, tangent, bitangent);
    mb_offset_ray_origin(inward.position, inward.geometric_normal, inward.extent, org);
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    const uint32_t n = mb_rays_of_sub(d->samples, d->kk, sample->sub), first = d->first[sample->sub];
    float uv[THICKNESS_POINTS][2], dirs[THICKNESS_POINTS][3];
    for (uint32_t i = 0; i < n; i += THICKNESS_POINTS) {
        const uint32_t got = n - i < THICKNESS_POINTS ? n - i : THICKNESS_POINTS;
        mb_sampler_points(sampler, texel->index, first + i, got, d->total, uv);
        mb_ao_directions(&inward, tangent, bitangent, (const float(*)[2])uv, got, dirs);
        for (uint32_t k = 0; k < got; ++k) {
            struct RTCRayHit rh;
            rh.ray.org_x = org[0], rh.ray.org_y = org[1], rh.ray.org_z = org[2];
            rh.ray.dir_x = dirs[k][0], rh.ray.dir_y = dirs[k][1], rh.ray.dir_z = dirs[k][2];
            rh.ray.tnear = 0.0f;
            rh.ray.tfar = d->distance;
            rh.ray.time = 0.0f;
            rh.ray.mask = MB_SCENE_MASK_HIGH;
            rh.ray.id = 0;
            rh.ray.flags = 0;
            rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
            rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
            rtcIntersect1(scene->scene, &ctx, &rh);
            const float t = rh.hit.geomID != RTC_INVALID_GEOMETRY_ID && rh.ray.tfar < d->distance ? rh.ray.tfar
                                                                                                   : d->distance;
            const double x = (double)t / (double)d->distance;
            s->sum += x;
            s->sum2 += x * x;
        }
    }
    s->rays += n;
    run->rays += n;
}

/* The variance of the mean of n values in [0, 1] whose sum and sum of squares are given: the
 * unbiased sample variance over n, or a single value's largest, 1/4, when n is 1. */
static double variance_of_mean(double sum, double sum2, uint32_t n)
{
    if (n < 2)
        return 0.25;
    const double mean = sum / n, s2 = (sum2 - mean * sum) / (n - 1);
    return s2 > 0 ? s2 / n : 0.0;
}

static int thickness_end(mb_pass_run *run, const mb_pass_texel *texel)
{
    const thickness_state *s = run->state;
    mb_pass_put(run->setup, MB_SIG_THICKNESS, texel->index,
                s->rays ? (float)(s->sum / s->rays) : mb_signal_neutral(MB_SIG_THICKNESS));
    mb_pass_put_variance(run->setup, MB_SIG_THICKNESS, texel->index,
                         s->rays ? (float)variance_of_mean(s->sum, s->sum2, s->rays) : 0.0f);
    return s->rays > 0;
}

const mb_pass mb_pass_thickness = {
    .name = "thickness",
    .reads = MB_INPUT_HIGH | MB_INPUT_PROJECTION,
    .traces_rays = 1,
    .rays_tally = MB_RAYS_THICKNESS,
    .writes = MB_SIGNAL_BIT(MB_SIG_THICKNESS),
    .denoised = MB_SIGNAL_BIT(MB_SIG_THICKNESS),
    .denoise_weights = MB_DENOISE_BY_OWN,
    .state_size = sizeof(thickness_state),
    .prepare = thickness_prepare,
    .release = free,
    .begin = thickness_begin,
    .accumulate = thickness_accumulate,
    .end = thickness_end,
    .estimate_rays = mb_pass_estimate_spread,
};
