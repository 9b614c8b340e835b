/* tangent_space.c - world vectors in the low poly's MikkTSpace frame, the frame the exported glTF
 * carries (mb_mesh_corner_frames): what the normal and bent-normal maps hold.
 *
 * The frame at a sample is what a MikkTSpace shader reconstructs per pixel: the corner normals
 * and tangents interpolated with the sample's barycentrics and NOT renormalised, bitangent
 * b = w * cross(n, t). The shader computes normalize(m.x t + m.y b + m.z n) from the map's m, so
 * the bake solves [t b n] m = V for m (Cramer's rule in double) and normalises it: decoding then
 * gives V back exactly up to quantisation, also where t, b, n are not orthonormal. */
#include "bake/pass.h"

#include "mesh/tangents.h"

#include <math.h>
#include <stdlib.h>

void mb_tangent_frames_free(void *frames)
{
    mb_tangent_frames *f = frames;
    if (!f)
        return;
    free(f->corner_normals);
    free(f->corner_tangents);
    free(f);
}

mb_result mb_tangent_frames_make(const mb_mesh *low, mb_tangent_frames **out, mb_error *err)
{
    const size_t nt = low->triangle_count;
    mb_tangent_frames *f = calloc(1, sizeof *f);
    if (f) {
        f->corner_normals = malloc(9 * nt * sizeof(float));
        f->corner_tangents = malloc(12 * nt * sizeof(float));
    }
    if (!f || !f->corner_normals || !f->corner_tangents) {
        mb_tangent_frames_free(f);
        return mb_error_set(err, MB_ERR_NOMEM, "tangent frames: out of memory for %zu triangles", nt);
    }
    mb_result r = mb_mesh_corner_frames(low, f->corner_normals, f->corner_tangents, err);
    if (r != MB_OK) {
        mb_tangent_frames_free(f);
        return r;
    }
    *out = f;
    return MB_OK;
}

static double det3(const double a[3], const double b[3], const double c[3])
{
    return a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
           a[2] * (b[0] * c[1] - b[1] * c[0]);
}

void mb_tangent_space_vector(const mb_tangent_frames *f, uint32_t triangle, const float bary[3],
                             const double world[3], double m[3])
{
    double n[3] = {0, 0, 0}, t[3] = {0, 0, 0}, b[3], w = 0;
    for (int k = 0; k < 3; ++k) {
        const float *cn = f->corner_normals + 9 * (size_t)triangle + 3 * k;
        const float *ct = f->corner_tangents + 12 * (size_t)triangle + 4 * k;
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
    double x = det3(world, b, n) / d, y = det3(t, world, n) / d, z = det3(t, b, world) / d;
    double len = sqrt(x * x + y * y + z * z);
    if (!(len > 0)) {
        m[0] = 0, m[1] = 0, m[2] = 1;
        return;
    }
    m[0] = x / len, m[1] = y / len, m[2] = z / len;
}

int mb_pass_put_unit_vector(const mb_pass_run *run, const mb_pass_texel *texel, const double sum[3], uint32_t count,
                            const mb_signal signals[3], const double fallback[3], int flip_y)
{
    double m[3] = {fallback[0], fallback[1], fallback[2]};
    double len = sqrt(sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]);
    if (count && len > 0)
        for (int c = 0; c < 3; ++c)
            m[c] = sum[c] / len;
    if (flip_y)
        m[1] = -m[1];
    for (int c = 0; c < 3; ++c)
        mb_pass_put(run->setup, signals[c], texel->index, (float)(m[c] * 0.5 + 0.5));
    return count > 0;
}
