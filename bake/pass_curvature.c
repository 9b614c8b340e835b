/* pass_curvature.c - curvature and cavity: the high poly's signed mean curvature per vertex
 * (mesh/curvature.c, computed once per bake), interpolated at each hit. No rays.
 *
 * Normalisation (scale-free): c = clamp(H / scale, -1, 1) with scale the area-weighted 90th
 * percentile of |H| over the high poly (mb_curvature_scale), so the same sculpt at any unit size
 * gives the same map. curvature = 0.5 + 0.5 c (0.5 flat, 1 strongly convex), cavity = max(0, -c)
 * (the concave part). A flat high poly (scale 0) gives 0.5 and 0. The texel is the mean over its
 * hits (mb_pass_averaging_inputs). */
#include "bake/pass.h"

#include "mesh/curvature.h"

#include <stdlib.h>

static mb_result curvature_prepare(const mb_bake_setup *setup, void **data, mb_error *err)
{
    const size_t nv = setup->high->vertex_count;
    float *h = malloc((nv ? nv : 1) * sizeof *h);
    double *area = malloc((nv ? nv : 1) * sizeof *area);
    mb_result r = h && area ? mb_mesh_mean_curvature(setup->high, h, area, err)
                            : mb_error_set(err, MB_ERR_NOMEM, "curvature: out of memory for %zu vertices", nv);
    if (r == MB_OK) {
        double scale = mb_curvature_scale(h, area, nv);
        for (size_t i = 0; i < nv; ++i)
            h[i] = scale > 0 ? (float)(h[i] / scale) : 0.0f;
        *data = h;
    } else {
        free(h);
    }
    free(area);
    return r;
}

static void curvature_accumulate(mb_pass_run *run, const mb_pass_texel *texel, const mb_pass_sample *sample)
{
    (void)texel;
    const float *h = run->data;
    const uint32_t *t = run->setup->high->indices + 3 * (size_t)sample->hit->triangle;
    double w[3];
    mb_hit_weights(sample->hit, w);
    double c = w[0] * h[t[0]] + w[1] * h[t[1]] + w[2] * h[t[2]];
    c = c < -1 ? -1 : c > 1 ? 1 : c;
    double v[2] = {0.5 + 0.5 * c, c < 0 ? -c : 0.0};
    mb_pass_mean_add(run, v, 2);
}

static int curvature_end(mb_pass_run *run, const mb_pass_texel *texel)
{
    static const mb_signal signals[2] = {MB_SIG_CURVATURE, MB_SIG_CAVITY};
    return mb_pass_mean_end(run, texel, signals, 2);
}

const mb_pass mb_pass_curvature = {
    .name = "curvature",
    .reads = MB_INPUT_HIGH | MB_INPUT_PROJECTION | MB_INPUT_FOOTPRINT,
    .inputs = mb_pass_averaging_high_inputs,
    .writes = MB_SIGNAL_BIT(MB_SIG_CURVATURE) | MB_SIGNAL_BIT(MB_SIG_CAVITY),
    .state_size = sizeof(mb_pass_mean),
    .prepare = curvature_prepare,
    .release = free,
    .begin = mb_pass_mean_begin,
    .accumulate = curvature_accumulate,
    .end = curvature_end,
};
