/* pass_height.c - the height map: the signed distance from the low poly's sample point P to the
 * projection's hit H along the projection direction, positive outward: dot(H - P, d) with d the
 * unit outward direction the projection searched along (the interpolated welded normal, or with
 * a cage, from P towards the cage's point). The texel is the mean over its hits, in double.
 *
 * Range: the given one (opts.height_range_given: [height_min, height_max] maps to [0, 1], values
 * outside clamp), or the bake's own min and max over its valid texels (finish, after every tile:
 * the bake holds the distances until then); both recorded in stats.height_min / height_max, which
 * HDRP's Min/Max (or Amplitude = max - min, Base = -min / (max - min)) take. An own range of no
 * extent (every hit at one height) writes 0.5. A sharded bake needs the given range, as each
 * shard would find its own. No rays. */
#include "bake/pass.h"

#include <math.h>

static mb_result height_prepare(const mb_bake_setup *setup, void **data, mb_error *err)
{
    const mb_bake_options *o = setup->opts;
    *data = NULL;
    if (o->height_range_given && !(isfinite(o->height_min) && isfinite(o->height_max) && o->height_min < o->height_max))
        return mb_error_set(err, MB_ERR_USAGE, "height: range %g..%g is not min < max", o->height_min, o->height_max);
    if (!o->height_range_given && setup->resolved->shard_count > 0)
        return mb_error_set(err, MB_ERR_USAGE, "height: a sharded bake needs the height range given (each shard "
                            "would find its own)");
    return MB_OK;
}

/* The sample's point on the low poly and the unit outward direction of its projection. */
static void projection_frame(const mb_projector *p, const mb_texel_sample *s, double point[3], double dir[3])
{
    const uint32_t *t = p->low->indices + 3 * (size_t)s->triangle;
    double cage[3] = {0, 0, 0};
    for (int c = 0; c < 3; ++c)
        point[c] = dir[c] = 0;
    for (int k = 0; k < 3; ++k)
        for (int c = 0; c < 3; ++c) {
            point[c] += (double)s->bary[k] * p->low->positions[3 * (size_t)t[k] + c];
            if (p->cage)
                cage[c] += (double)s->bary[k] * p->cage->positions[3 * (size_t)p->cage->indices[3 * (size_t)s->triangle + k] + c];
            else
                dir[c] += (double)s->bary[k] * p->low_normals[3 * (size_t)t[k] + c];
        }
    if (p->cage)
        for (int c = 0; c < 3; ++c)
            dir[c] = cage[c] - point[c];
    const double len = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    for (int c = 0; c < 3; ++c)
        dir[c] = len > 0 ? dir[c] / len : 0;
}

static void height_accumulate(mb_pass_run *run, const mb_pass_texel *texel, const mb_pass_sample *sample)
{
    (void)texel;
    const mb_projector *p = run->setup->projector;
    double point[3], dir[3], hit[3];
    projection_frame(p, sample->low, point, dir);
    mb_hit_world_position(p->scene, sample->hit, hit);
    const double h = (hit[0] - point[0]) * dir[0] + (hit[1] - point[1]) * dir[1] + (hit[2] - point[2]) * dir[2];
    mb_pass_mean_add(run, &h, 1);
}

static int height_end(mb_pass_run *run, const mb_pass_texel *texel)
{
    const mb_pass_mean *m = run->state;
    const mb_bake_options *o = run->setup->opts;
    if (!m->count) {
        mb_pass_put(run->setup, MB_SIG_HEIGHT, texel->index, mb_signal_neutral(MB_SIG_HEIGHT));
        return 0;
    }
    double h = m->sum[0] / m->count;
    if (o->height_range_given) {
        h = (h - o->height_min) / (o->height_max - o->height_min);
        h = h < 0 ? 0 : h > 1 ? 1 : h;
    }
    mb_pass_put(run->setup, MB_SIG_HEIGHT, texel->index, (float)h);
    return 1;
}

/* The own range over the valid texels, then the distances mapped onto it. */
static mb_result height_finish(const mb_bake_setup *setup, void *data, const uint8_t *coverage, const uint8_t *miss,
                               mb_bake_stats *stats, mb_error *err)
{
    (void)data, (void)err;
    const mb_bake_options *o = setup->opts;
    if (o->height_range_given) {
        stats->height_min = o->height_min;
        stats->height_max = o->height_max;
        return MB_OK;
    }
    float *plane = setup->planes[MB_SIG_HEIGHT];
    double lo = INFINITY, hi = -INFINITY;
    for (size_t i = 0; i < (size_t)stats->texels; ++i)
        if (coverage[i] && !miss[i]) {
            lo = plane[i] < lo ? plane[i] : lo;
            hi = plane[i] > hi ? plane[i] : hi;
        }
    if (!(lo <= hi))
        lo = hi = 0; /* no valid texel */
    stats->height_min = lo;
    stats->height_max = hi;
    for (size_t i = 0; i < (size_t)stats->texels; ++i)
        plane[i] = !(coverage[i] && !miss[i]) ? mb_signal_neutral(MB_SIG_HEIGHT)
                   : hi > lo                  ? (float)(((double)plane[i] - lo) / (hi - lo))
                                              : 0.5f;
    return MB_OK;
}

const mb_pass mb_pass_height = {
    .name = "height",
    .reads = MB_INPUT_HIGH | MB_INPUT_PROJECTION | MB_INPUT_FOOTPRINT,
    .inputs = mb_pass_averaging_high_inputs,
    .writes = MB_SIGNAL_BIT(MB_SIG_HEIGHT),
    .state_size = sizeof(mb_pass_mean),
    .prepare = height_prepare,
    .begin = mb_pass_mean_begin,
    .accumulate = height_accumulate,
    .end = height_end,
    .finish = height_finish,
};
