/* groups.c - bake groups: each group's low triangles baked from its own high triangles, merged
 * into one atlas and padded once.
 *
 * MB_AO_SCOPE_GROUP: one scene per group, of its own high triangles: exactly the scene a bake of
 * that group alone builds (its unit frame, its BVH), so its texels are that bake's bits.
 * MB_AO_SCOPE_ALL: one scene of the whole high poly, built once and traced by every group; the
 * projection's context filter passes over the other groups' triangles (mb_bake_options'
 * projection_groups), so they only occlude. One scene per group holding the rest as an AO-only
 * geometry was measured first: every group then builds a BVH of the whole asset (36 parts: 7.1 s
 * of builds against 0.37 s, bench/bake_groups.sh). Each group bakes as shard 1 of 1, which keeps
 * the passes' validity and skips padding; the merge then pads the whole atlas. */
#include "maskbake.h"

#include <stdlib.h>
#include <string.h>

void mb_bake_stats_add_work(mb_bake_stats *sum, const mb_bake_stats *st)
{
    sum->rays_projection += st->rays_projection;
    sum->rays_ao += st->rays_ao;
    sum->rays_thickness += st->rays_thickness;
    sum->projection_samples += st->projection_samples;
    sum->projection_hits += st->projection_hits;
    sum->backface_hits += st->backface_hits;
    sum->outside_in_disagreements += st->outside_in_disagreements;
    sum->uv_clipped_triangles += st->uv_clipped_triangles;
    sum->cage_vertices_not_enclosing += st->cage_vertices_not_enclosing;
    sum->seconds_scene_build += st->seconds_scene_build;
    sum->seconds_bake += st->seconds_bake;
    sum->seconds_padding += st->seconds_padding;
    sum->seconds_denoise += st->seconds_denoise;
    for (int p = 0; p < sum->pass_count && p < st->pass_count; ++p) {
        sum->passes[p].rays += st->passes[p].rays;
        sum->passes[p].texels += st->passes[p].texels;
        sum->passes[p].seconds += st->passes[p].seconds;
    }
}

/* keep[t] = (groups[t] == g) for count triangles (want nonzero), or != g (want zero); returns
 * how many are kept. */
static size_t group_keep(const uint32_t *groups, size_t count, uint32_t g, int want, unsigned char *keep)
{
    size_t kept = 0;
    for (size_t t = 0; t < count; ++t)
        kept += keep[t] = (unsigned char)((groups[t] == g) == (want != 0));
    return kept;
}

/* Copies part's texels that part covers and dst does not into dst (every plane, validity and
 * diagnostic); returns the texels both cover. */
static uint64_t merge_covered(mb_bake_result *dst, const mb_bake_result *part)
{
    const size_t texels = (size_t)dst->width * (size_t)dst->height;
    uint64_t both = 0;
    for (size_t i = 0; i < texels; ++i) {
        if (!part->coverage[i])
            continue;
        if (dst->coverage[i]) {
            ++both;
            continue;
        }
        for (int s = 0; s < MB_SIG_COUNT; ++s)
            if (dst->signals[s] && part->signals[s])
                dst->signals[s][i] = part->signals[s][i];
        dst->coverage[i] = 1;
        dst->miss[i] = part->miss[i];
        if (dst->ao_rays && part->ao_rays)
            dst->ao_rays[i] = part->ao_rays[i], dst->ao_error[i] = part->ao_error[i];
        for (int g = 0; g < dst->valid_count && g < part->valid_count; ++g)
            dst->valid[g][i] = part->valid[g][i];
    }
    return both;
}

/* Bakes group g: its low and cage triangles from its high triangles alone (MB_AO_SCOPE_GROUP),
 * or from the whole high poly's scene `all` with the projection kept to the group's (ALL). */
static mb_result bake_group(const mb_mesh *low, const mb_mesh *high, const mb_bake_options *opts,
                            const mb_bake_groups *groups, const mb_high_scene *all, uint32_t g,
                            unsigned char *keep_low, unsigned char *keep_high, mb_bake_result *res, mb_error *err)
{
    mb_mesh low_g = {0}, cage_g = {0}, high_g = {0};
    mb_bake_options o = *opts;
    o.shard_index = o.shard_count = 1; /* validity kept, padding left to the merge */
    o.scene = all;
    if (all)
        o.projection_groups = groups->high_groups, o.projection_group = g;
    mb_result r = mb_mesh_select_triangles(low, keep_low, &low_g, err);
    if (r == MB_OK && opts->cage && (r = mb_mesh_select_triangles(opts->cage, keep_low, &cage_g, err)) == MB_OK)
        o.cage = &cage_g;
    if (r == MB_OK && !all)
        r = mb_mesh_select_triangles(high, keep_high, &high_g, err);
    if (r == MB_OK)
        r = mb_bake(&low_g, all ? high : &high_g, &o, res, err);
    mb_mesh_free(&low_g);
    mb_mesh_free(&cage_g);
    mb_mesh_free(&high_g);
    return r;
}

mb_result mb_bake_grouped(const mb_mesh *low, const mb_mesh *high, const mb_bake_options *opts,
                          const mb_bake_groups *groups, mb_bake_result *out, mb_error *err)
{
    static const mb_bake_options defaults;
    opts = opts ? opts : &defaults;
    if (!out)
        return mb_error_set(err, MB_ERR_USAGE, "bake groups: no result struct");
    memset(out, 0, sizeof *out);
    if (!low || !high || !groups || !groups->low_groups || !groups->high_groups || !groups->group_count)
        return mb_error_set(err, MB_ERR_USAGE, "bake groups: a low and a high poly and their groups are needed");
    if (opts->shard_count)
        return mb_error_set(err, MB_ERR_USAGE, "bake groups: a grouped bake cannot be sharded");
    if (opts->denoise == MB_DENOISE_ON)
        return mb_error_set(err, MB_ERR_USAGE, "bake groups: a grouped bake cannot be denoised (each group bakes "
                            "unpadded, and the filter would stop at every group's border)");
    if ((opts->signals & MB_SIGNAL_BIT(MB_SIG_HEIGHT)) && !opts->height_range_given)
        return mb_error_set(err, MB_ERR_USAGE, "bake groups: a grouped height map needs a height range (each group's "
                            "map would have a range of its own)");
    if (opts->cage && opts->cage->triangle_count != low->triangle_count)
        return mb_error_set(err, MB_ERR_INPUT, "cage: %zu triangles, the low poly %zu", opts->cage->triangle_count,
                            low->triangle_count);
    for (size_t t = 0; t < low->triangle_count; ++t)
        if (groups->low_groups[t] != MB_GROUP_NONE && groups->low_groups[t] >= groups->group_count)
            return mb_error_set(err, MB_ERR_USAGE, "bake groups: low triangle %zu is in group %u of %zu", t,
                                (unsigned)groups->low_groups[t], groups->group_count);
    unsigned char *keep_low = malloc(low->triangle_count + 1), *keep_high = malloc(high->triangle_count + 1);
    if (!keep_low || !keep_high) {
        free(keep_low);
        free(keep_high);
        return mb_error_set(err, MB_ERR_NOMEM, "bake groups: out of memory");
    }
    mb_result r = MB_OK;
    mb_bake_result res;
    memset(&res, 0, sizeof res);
    /* MB_AO_SCOPE_ALL: the whole high poly's scene, every group's: the caller's, or built here. */
    mb_high_scene *built = NULL;
    const mb_high_scene *all = groups->ao_scope == MB_AO_SCOPE_ALL ? opts->scene : NULL;
    mb_bake_plan plan;
    if ((r = mb_bake_plan_passes(NULL, opts, &plan, err)) == MB_OK && plan.needs_scene &&
        groups->ao_scope == MB_AO_SCOPE_ALL && !all && (r = mb_high_scene_build(high, opts, &built, err)) == MB_OK)
        all = built;
    uint64_t overlap = 0;
    int first = 1;
    for (size_t g = 0; g < groups->group_count && r == MB_OK; ++g) { /* r: the plan and the scene */
        if (groups->group_stats)
            memset(&groups->group_stats[g], 0, sizeof groups->group_stats[g]);
        if (!group_keep(groups->low_groups, low->triangle_count, (uint32_t)g, 1, keep_low))
            continue;
        if (!group_keep(groups->high_groups, high->triangle_count, (uint32_t)g, 1, keep_high)) {
            r = mb_error_set(err, MB_ERR_INPUT, "bake groups: group %zu has low-poly triangles and no high-poly ones", g);
            break;
        }
        if ((r = bake_group(low, high, opts, groups, all, (uint32_t)g, keep_low, keep_high, &res, err)) != MB_OK)
            break;
        if (built && first) /* the one build is the first group's */
            res.stats.seconds_scene_build = mb_high_scene_build_seconds(built);
        if (groups->group_stats)
            groups->group_stats[g] = res.stats;
        overlap += res.stats.overlap_texels;
        if (first) { /* the first group's result becomes the atlas: its uncovered texels hold the neutrals */
            *out = res;
            memset(&res, 0, sizeof res);
            first = 0;
            continue;
        }
        overlap += merge_covered(out, &res);
        mb_bake_stats_add_work(&out->stats, &res.stats);
        mb_bake_result_free(&res);
    }
    free(keep_low);
    free(keep_high);
    mb_high_scene_free(built);
    if (r == MB_OK && first)
        r = mb_error_set(err, MB_ERR_INPUT, "bake groups: no low-poly triangle is in a group");
    if (r != MB_OK) {
        mb_bake_result_free(out);
        return r;
    }
    mb_bake_stats *st = &out->stats;
    const size_t texels = (size_t)out->width * (size_t)out->height;
    st->covered_texels = st->miss_texels = st->ao_zero_texels = 0;
    for (size_t i = 0; i < texels; ++i) {
        st->covered_texels += out->coverage[i];
        st->miss_texels += out->coverage[i] && out->miss[i];
        st->ao_zero_texels += out->signals[MB_SIG_AO] && out->coverage[i] && !out->miss[i] &&
                              out->signals[MB_SIG_AO][i] == 0.0f;
    }
    st->overlap_texels = overlap;
    st->shard_index = st->shard_count = 0;
    st->tiles_baked = st->tiles_total;
    const double seconds_padding = st->seconds_padding;
    r = mb_bake_pad(out, opts->progress, opts->progress_user, err);
    st->seconds_padding += seconds_padding;
    for (int g = 0; g < out->valid_count; ++g)
        free(out->valid[g]), out->valid[g] = NULL;
    out->valid_count = 0;
    if (r != MB_OK)
        mb_bake_result_free(out);
    return r;
}
