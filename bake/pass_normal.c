/* pass_normal.c - the tangent-space normal map: the high poly's shading normal at each hit,
 * expressed in the low poly's MikkTSpace frame, the frame the exported glTF carries
 * (mb_mesh_corner_frames).
 *
 * The frame at a sample is what a MikkTSpace shader reconstructs per pixel: the corner normals
 * and tangents interpolated with the sample's barycentrics and NOT renormalised, bitangent
 * b = w * cross(n, t). The shader computes normalize(m.x t + m.y b + m.z n) from the map's m, so
 * the bake solves [t b n] m = N for m (Cramer's rule in double) and normalises it: decoding then
 * gives N back exactly up to quantisation, also where t, b, n are not orthonormal. The texel's
 * vector is the normalised mean over its hits (mb_pass_averaging_inputs: the projection's K x K
 * positions, or the footprint's), each m in the frame at its own position, stored as m * 0.5 + 0.5; DirectX negates m.y. */
#include "bake/pass.h"

#include "mesh/tangents.h"

#include <math.h>
#include <stdlib.h>

typedef struct normal_data {
    float *corner_normals;  /* 9 * low triangles */
    float *corner_tangents; /* 12 * low triangles */
} normal_data;

typedef struct normal_state {
    double sum[3];
    uint32_t count;
} normal_state;

static void normal_release(void *data)
{
    normal_data *d = data;
    if (!d)
        return;
    free(d->corner_normals);
    free(d->corner_tangents);
    free(d);
}

static mb_result normal_prepare(const mb_bake_setup *setup, void **data, mb_error *err)
{
    const size_t nt = setup->low->triangle_count;
    normal_data *d = calloc(1, sizeof *d);
    if (d) {
        d->corner_normals = malloc(9 * nt * sizeof(float));
        d->corner_tangents = malloc(12 * nt * sizeof(float));
    }
    if (!d || !d->corner_normals || !d->corner_tangents) {
        normal_release(d);
        return mb_error_set(err, MB_ERR_NOMEM, "normal: out of memory for %zu triangles' frames", nt);
    }
    mb_result r = mb_mesh_corner_frames(setup->low, d->corner_normals, d->corner_tangents, err);
    if (r != MB_OK) {
        normal_release(d);
        return r;
    }
    *data = d;
    return MB_OK;
}

static double det3(const double a[3], const double b[3], const double c[3])
{
    return a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
           a[2] * (b[0] * c[1] - b[1] * c[0]);
}

/* The unit tangent-space vector m of world normal `world` at barycentrics bary of low triangle
 * `triangle` (the frame described at the top). */
static void tangent_space_normal(const float *corner_normals, const float *corner_tangents,
                                 uint32_t triangle, const float bary[3], const float world[3], double m[3])
{
    double n[3] = {0, 0, 0}, t[3] = {0, 0, 0}, b[3], w = 0, N[3] = {world[0], world[1], world[2]};
    for (int k = 0; k < 3; ++k) {
        const float *cn = corner_normals + 9 * (size_t)triangle + 3 * k;
        const float *ct = corner_tangents + 12 * (size_t)triangle + 4 * k;
        for (int c = 0; c < 3; ++c) {
            n[c] += (double)bary[k] * cn[c];
            t[c] += (double)bary[k] * ct[c];
        }
        w += (double)bary[k] * ct[3];
    }
    double sign = w < 0 ? -1.0 : 1.0;
    b[0] = sign * (n[1] * t[2] - n[2] * t[1]);
    b[1] = sign * (n[2] * t[0] - n[0] * t[2]);
    b[2] = sign * (n[0] * t[1] - n[1] * t[0]);
    double d = det3(t, b, n);
    if (!(fabs(d) > 1e-300)) { /* no frame (a degenerate corner): the flat normal */
        m[0] = 0, m[1] = 0, m[2] = 1;
        return;
    }
    double x = det3(N, b, n) / d, y = det3(t, N, n) / d, z = det3(t, b, N) / d;
    double len = sqrt(x * x + y * y + z * z);
    if (!(len > 0)) {
        m[0] = 0, m[1] = 0, m[2] = 1;
        return;
    }
    m[0] = x / len, m[1] = y / len, m[2] = z / len;
}

static void normal_begin(mb_pass_run *run, const mb_pass_texel *texel)
{
    (void)texel;
    normal_state *s = run->state;
    s->sum[0] = s->sum[1] = s->sum[2] = 0;
    s->count = 0;
}

static void normal_accumulate(mb_pass_run *run, const mb_pass_texel *texel, const mb_pass_sample *sample)
{
    (void)texel;
    const normal_data *d = run->data;
    normal_state *s = run->state;
    double m[3];
    tangent_space_normal(d->corner_normals, d->corner_tangents, sample->low->triangle, sample->low->bary,
                         sample->hit->shading_normal, m);
    for (int c = 0; c < 3; ++c)
        s->sum[c] += m[c];
    s->count++;
}

static int normal_end(mb_pass_run *run, const mb_pass_texel *texel)
{
    const normal_state *s = run->state;
    double m[3] = {0, 0, 1};
    double len = sqrt(s->sum[0] * s->sum[0] + s->sum[1] * s->sum[1] + s->sum[2] * s->sum[2]);
    if (s->count && len > 0)
        for (int c = 0; c < 3; ++c)
            m[c] = s->sum[c] / len;
    if (run->setup->opts->normal_convention == MB_NORMAL_DIRECTX)
        m[1] = -m[1];
    const mb_signal sig[3] = {MB_SIG_NORMAL_X, MB_SIG_NORMAL_Y, MB_SIG_NORMAL_Z};
    for (int c = 0; c < 3; ++c)
        mb_pass_put(run->setup, sig[c], texel->index, (float)(m[c] * 0.5 + 0.5));
    return s->count > 0;
}

static uint32_t normal_inputs(const mb_bake_stats *resolved)
{
    return mb_pass_averaging_inputs(MB_INPUT_HIGH | MB_INPUT_PROJECTION | MB_INPUT_LOW, resolved);
}

const mb_pass mb_pass_normal = {
    .name = "normal",
    .reads = MB_INPUT_HIGH | MB_INPUT_PROJECTION | MB_INPUT_LOW | MB_INPUT_FOOTPRINT,
    .inputs = normal_inputs,
    .writes = MB_SIGNAL_BIT(MB_SIG_NORMAL_X) | MB_SIGNAL_BIT(MB_SIG_NORMAL_Y) | MB_SIGNAL_BIT(MB_SIG_NORMAL_Z),
    .state_size = sizeof(normal_state),
    .prepare = normal_prepare,
    .release = normal_release,
    .begin = normal_begin,
    .accumulate = normal_accumulate,
    .end = normal_end,
};
