/* groups.c - a bake job's bake groups: the low and high parts matched by name (mesh/parts.c),
 * the grouped bake (bake/groups.c) and the "groups" list of report.json and plan. */
#include "job/job_internal.h"

#include <stdlib.h>
#include <string.h>

mb_result job_groups_match(const mb_job_options *a, const mb_mesh *low, const mb_mesh *high, job_groups *g,
                           mb_error *err)
{
    memset(g, 0, sizeof *g);
    if (!low->triangle_parts && !high->triangle_parts)
        return mb_error_set(err, MB_ERR_INPUT, "%s, %s: " OPT("groups") " name, but neither names its parts (OBJ o or g, "
                            "glTF node or mesh names)", a->low.path, a->high.path);
    mb_part_match_options mo = {.low_suffixes = a->low_suffixes && a->low_suffixes[0] ? a->low_suffixes : NULL,
                                .high_suffixes = a->high_suffixes && a->high_suffixes[0] ? a->high_suffixes : NULL,
                                .pairs = a->group_pairs && a->group_pairs[0] ? a->group_pairs : NULL};
    mb_error why = {{0}};
    mb_result r = mb_parts_match(low, high, &mo, &g->match, &why);
    if (r != MB_OK)
        return mb_error_set(err, r, "%s, %s: %s", a->low.path, a->high.path, why.message);
    if (g->match.unmatched_high) {
        char list[640] = "";
        for (size_t p = 0; p < mb_mesh_part_count(high); ++p) {
            const size_t used = strlen(list);
            if (g->match.high_part_groups[p] == MB_GROUP_NONE && used + 4 < sizeof list)
                snprintf(list + used, sizeof list - used, "%s'%s'", used ? ", " : "", mb_mesh_part_name(high, p));
        }
        const int one = g->match.unmatched_high == 1;
        char text[1024];
        snprintf(text, sizeof text, "%s: %zu high-poly part%s match%s no low-poly part, so %s: %s", a->high.path,
                 g->match.unmatched_high, one ? "" : "s", one ? "es" : "",
                 a->ao_scope == MB_AO_SCOPE_GROUP ? "nothing bakes from it (" OPT("ao_scope") " group)" : "it only occludes",
                 list);
        job_say(a, MB_JOB_WARNING, text);
    }
    return MB_OK;
}

mb_result job_groups_bake(const mb_job_options *a, const mb_mesh *low, const mb_mesh *high, job_groups *g,
                          mb_bake_result *res, mb_error *err)
{
    free(g->stats);
    if (!(g->stats = calloc(g->match.group_count, sizeof *g->stats)))
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory");
    mb_bake_groups bg = {.group_count = g->match.group_count, .low_groups = g->match.low_triangle_groups,
                         .high_groups = g->match.high_triangle_groups, .ao_scope = (mb_ao_scope)a->ao_scope,
                         .group_stats = g->stats};
    return mb_bake_grouped(low, high, &a->bake, &bg, res, err);
}

/* The names of m's parts in group grp, as a JSON list; *triangles gets their triangle count. */
static json_t *parts_list(const mb_mesh *m, const uint32_t *part_groups, uint32_t grp, const uint32_t *tri_groups,
                          uint64_t *triangles)
{
    json_t *list = json_array();
    for (size_t p = 0; list && p < mb_mesh_part_count(m); ++p)
        if (part_groups[p] == grp)
            json_array_append_new(list, json_string(mb_mesh_part_name(m, p)));
    *triangles = 0;
    for (size_t t = 0; t < m->triangle_count; ++t)
        *triangles += tri_groups[t] == grp;
    return list;
}

json_t *job_groups_json(const mb_job_options *a, const job_groups *g, const mb_mesh *low, const mb_mesh *high)
{
    json_t *o = json_object(), *list = json_array();
    if (!o || !list || json_object_set_new(o, "ao_scope", json_string(a->ao_scope == MB_AO_SCOPE_GROUP ? "group" : "all")) ||
        json_object_set_new(o, "groups", list)) {
        json_decref(o);
        return NULL;
    }
    for (size_t k = 0; k < g->match.group_count; ++k) {
        uint64_t nl = 0, nh = 0;
        json_t *e = json_object();
        json_array_append_new(list, e);
        json_object_set_new(e, "name", json_string(g->match.names[k].name));
        json_object_set_new(e, "low_parts", parts_list(low, g->match.low_part_groups, (uint32_t)k,
                                                       g->match.low_triangle_groups, &nl));
        json_object_set_new(e, "high_parts", parts_list(high, g->match.high_part_groups, (uint32_t)k,
                                                        g->match.high_triangle_groups, &nh));
        json_object_set_new(e, "low_triangles", json_integer((json_int_t)nl));
        json_object_set_new(e, "high_triangles", json_integer((json_int_t)nh));
        if (g->stats) {
            const mb_bake_stats *s = &g->stats[k];
            json_object_set_new(e, "covered_texels", json_integer((json_int_t)s->covered_texels));
            json_object_set_new(e, "miss_texels", json_integer((json_int_t)s->miss_texels));
            json_object_set_new(e, "ray_front", json_real(s->ray_front));
            json_object_set_new(e, "ray_back", json_real(s->ray_back));
            json_object_set_new(e, "ao_distance", json_real(s->ao_distance));
            json_object_set_new(e, "seconds_scene_build", json_real(s->seconds_scene_build));
        }
    }
    uint64_t none = 0;
    json_object_set_new(o, "unmatched_high_parts", parts_list(high, g->match.high_part_groups, MB_GROUP_NONE,
                                                              g->match.high_triangle_groups, &none));
    json_object_set_new(o, "unmatched_high_triangles", json_integer((json_int_t)none));
    return o;
}

void job_groups_free(job_groups *g)
{
    if (!g)
        return;
    mb_part_groups_free(&g->match);
    free(g->stats);
    memset(g, 0, sizeof *g);
}

mb_result mb_job_groups_plan(const mb_job_options *o, const mb_mesh *low, const mb_mesh *high, struct json_t **groups,
                             mb_error *err)
{
    job_groups g;
    mb_error e = {{0}};
    *groups = NULL;
    mb_result r = job_groups_match(o, low, high, &g, &e);
    if (r == MB_OK && !(*groups = job_groups_json(o, &g, low, high)))
        r = mb_error_set(&e, MB_ERR_NOMEM, "out of memory");
    job_groups_free(&g);
    if (r != MB_OK && err)
        job_spell(o, e.message, err->message, sizeof err->message);
    return r;
}
