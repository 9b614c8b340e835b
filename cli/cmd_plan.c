/* cmd_plan.c - `maskbake plan`: the passes a bake with these settings would run, which output
 * channels need each, and their estimated rays; bakes nothing (cli/bake_args.c reads the same
 * flags and job files as `maskbake bake`). */
#define _POSIX_C_SOURCE 200809L
#include "cli/bake_args.h"
#include "cli/bake_job.h"
#include "cli/cli.h"
#include "maskbake/report.h"

#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CMD "plan"

static json_t *signal_names(mb_signal_set signals)
{
    json_t *list = json_array();
    for (int s = 0; s < MB_SIG_COUNT; ++s)
        if (signals & MB_SIGNAL_BIT(s))
            json_array_append_new(list, json_string(mb_signal_name((mb_signal)s)));
    return list;
}

/* 12,345,678 */
static const char *grouped(uint64_t v, char *buf, size_t n)
{
    char digits[32];
    snprintf(digits, sizeof digits, "%llu", (unsigned long long)v);
    size_t len = strlen(digits), at = 0;
    for (size_t i = 0; i < len && at + 2 < n; ++i) {
        if (i && (len - i) % 3 == 0)
            buf[at++] = ',';
        buf[at++] = digits[i];
    }
    buf[at] = 0;
    return buf;
}

/* --udim: the tiles the low poly uses (used: MB_UDIM_COUNT flags), as a JSON array. */
static json_t *tile_list(const unsigned char *used)
{
    json_t *list = json_array();
    for (int i = 0; i < MB_UDIM_COUNT; ++i)
        if (used[i])
            json_array_append_new(list, json_integer(MB_UDIM_FIRST + i));
    return list;
}

/* --udim: the plan of low with each pass's estimated rays summed over its tiles' own plans
 * (tiles: MB_UDIM_COUNT flags), since every tile bakes a map of its own. */
static mb_result plan_tiles(const mb_mesh *low, const mb_bake_options *opts, const unsigned char *tiles,
                            mb_bake_plan *plan, mb_error *err)
{
    mb_result r = mb_bake_plan_passes(low, opts, plan, err);
    unsigned char *keep = r == MB_OK ? malloc(low->triangle_count) : NULL;
    if (r == MB_OK && !keep)
        r = mb_error_set(err, MB_ERR_NOMEM, "out of memory");
    plan->estimated_rays = 0;
    for (int p = 0; p < plan->pass_count; ++p)
        plan->passes[p].estimated_rays = 0, plan->passes[p].traces_rays = 0;
    for (int i = 0; r == MB_OK && i < MB_UDIM_COUNT; ++i) {
        if (!tiles[i])
            continue;
        for (size_t t = 0; t < low->triangle_count; ++t)
            keep[t] = mb_udim_of_triangle(low, t) == MB_UDIM_FIRST + i;
        mb_mesh tile = {0};
        mb_bake_plan own;
        if ((r = mb_mesh_select_triangles(low, keep, &tile, err)) == MB_OK &&
            (r = mb_bake_plan_passes(&tile, opts, &own, err)) == MB_OK) {
            for (int p = 0; p < plan->pass_count && p < own.pass_count; ++p) { /* one plan: the same passes */
                plan->passes[p].estimated_rays += own.passes[p].estimated_rays;
                plan->passes[p].traces_rays |= own.passes[p].traces_rays;
            }
            plan->estimated_rays += own.estimated_rays;
        }
        mb_mesh_free(&tile);
    }
    free(keep);
    return r;
}

static int print_json(const bake_args *a, const mb_bake_plan *plan, int low_given, const unsigned char *tiles,
                      json_t *groups)
{
    json_t *root = json_object(), *passes = json_array(), *outputs = json_array();
    json_object_set_new(root, "width", json_integer(plan->width));
    json_object_set_new(root, "height", json_integer(plan->height));
    json_object_set_new(root, "samples", json_integer(plan->samples));
    json_object_set_new(root, "supersample", json_integer(plan->supersample));
    json_object_set_new(root, "footprint_samples", json_integer(plan->footprint_samples));
    json_object_set_new(root, "low", low_given ? json_string(a->low.path) : json_null());
    json_object_set_new(root, "signals", signal_names(plan->signals));
    for (int i = 0; i < a->output_count; ++i)
        json_array_append_new(outputs, json_string(a->outputs[i].name));
    if (a->want_gltf)
        json_array_append_new(outputs, json_string(a->glb ? "model.glb" : "model.gltf"));
    json_object_set_new(root, "outputs", outputs);
    if (a->udim) /* null without --low: the tiles are the low poly's */
        json_object_set_new(root, "tiles", low_given ? tile_list(tiles) : json_null());
    json_object_set_new(root, "needs_high", json_boolean(plan->needs_high));
    json_object_set_new(root, "needs_scene", json_boolean(plan->needs_scene));
    json_object_set_new(root, "estimated_rays", json_integer((json_int_t)plan->estimated_rays));
    for (int p = 0; p < plan->pass_count; ++p) {
        const mb_plan_pass *pp = &plan->passes[p];
        json_t *o = json_object(), *needed = json_array();
        char text[2048];
        mb_report_slots_reading(a->outputs, a->output_count, &a->channels, pp->needed_by, text, sizeof text, needed);
        json_object_set_new(o, "name", json_string(pp->name));
        json_object_set_new(o, "signals", signal_names(pp->signals));
        json_object_set_new(o, "needed_by", needed);
        json_object_set_new(o, "reads_high", json_boolean(pp->reads_high));
        json_object_set_new(o, "traces_rays", json_boolean(pp->traces_rays));
        json_object_set_new(o, "estimated_rays", json_integer((json_int_t)pp->estimated_rays));
        json_array_append_new(passes, o);
    }
    json_object_set_new(root, "passes", passes);
    if (groups)
        json_object_set(root, "groups", groups);
    int ok = json_dumpf(root, stdout, JSON_INDENT(2) | JSON_PRESERVE_ORDER) == 0;
    json_decref(root);
    if (!ok)
        return mb_cli_fail(CMD, MB_ERR_OUTPUT, NULL);
    putchar('\n');
    return 0;
}

/* One line a group: "group NAME: low A, B <- high C" and the high parts in none. */
static void print_groups(const json_t *groups)
{
    size_t i, j;
    json_t *g, *name;
    printf("bake groups (AO sees %s):\n", json_string_value(json_object_get(groups, "ao_scope")));
    json_array_foreach(json_object_get(groups, "groups"), i, g) {
        printf("  group '%s': low", json_string_value(json_object_get(g, "name")));
        json_array_foreach(json_object_get(g, "low_parts"), j, name)
            printf("%s '%s'", j ? "," : "", json_string_value(name));
        printf(" <- high");
        json_array_foreach(json_object_get(g, "high_parts"), j, name)
            printf("%s '%s'", j ? "," : "", json_string_value(name));
        printf("\n");
    }
    const int all = !strcmp(json_string_value(json_object_get(groups, "ao_scope")), "all");
    json_array_foreach(json_object_get(groups, "unmatched_high_parts"), j, name)
        printf("  high part '%s' is in no group (%s)\n", json_string_value(name),
               all ? "it only occludes" : "nothing bakes from it");
}

static void print_text(const bake_args *a, const mb_bake_plan *plan, int low_given, const unsigned char *tiles)
{
    char n1[32];
    char refined[48] = "";
    if (!a->opts.footprint_samples) /* the default: the plan counts each texel's first positions */
        snprintf(refined, sizeof refined, " (%d where they spread)", MB_FOOTPRINT_SAMPLES_REFINED);
    printf("maskbake plan: %dx%d, %d samples, supersample %d, footprint %d%s; %s\n", plan->width, plan->height,
           plan->samples, plan->supersample, plan->footprint_samples, refined,
           low_given ? "rays counted over the low poly's covered texels"
                     : "no --low: rays counted as if every texel were covered (an upper bound)");
    printf("outputs:");
    for (int i = 0; i < a->output_count; ++i)
        printf(" %s", a->outputs[i].name);
    if (a->want_gltf)
        printf(" %s", a->glb ? "model.glb" : "model.gltf");
    printf("\n");
    if (a->udim) { /* the tiles, and the first one's first file as an example of their names */
        int first = 0;
        printf("udim tiles:%s", low_given ? "" : " those of --low");
        for (int i = 0; i < MB_UDIM_COUNT; ++i)
            if (tiles[i]) {
                printf(" %d", MB_UDIM_FIRST + i);
                first = first ? first : MB_UDIM_FIRST + i;
            }
        char tile[MB_UDIM_NAME_MAX] = "", why[200];
        const char *name = a->output_count ? a->outputs[0].name : "mask.png", *dot = strrchr(name, '.');
        const int base = dot && dot != name ? (int)(dot - name) : (int)strlen(name);
        mb_udim_name(a->udim_name, first ? first : MB_UDIM_FIRST, tile, sizeof tile, why, sizeof why);
        printf(" (one set of maps each: %.*s%s%s, ...)\n", base, name, tile, name + base);
    }
    if (!plan->pass_count) {
        printf("no pass: every source is a constant or an image (only the UV coverage is rasterized)\n");
        return;
    }
    printf("%-16s %16s  %s\n", "pass", "estimated rays", "needed by");
    for (int p = 0; p < plan->pass_count; ++p) {
        const mb_plan_pass *pp = &plan->passes[p];
        char text[2048];
        mb_report_slots_reading(a->outputs, a->output_count, &a->channels, pp->needed_by, text, sizeof text, NULL);
        printf("%-16s %16s  %s\n", pp->name, grouped(pp->estimated_rays, n1, sizeof n1), text);
    }
    printf("%-16s %16s\n", "total", grouped(plan->estimated_rays, n1, sizeof n1));
    printf("%s\n", plan->needs_high ? "the high poly is loaded and an Embree scene built"
                                    : "no high poly is loaded and no scene built");
}

/* The bake groups' warning (high parts in no group), as bake says it. */
static void plan_warning(void *user, mb_job_message kind, const char *text)
{
    (void)user;
    fprintf(stderr, "maskbake " CMD ": %s: %s\n", kind == MB_JOB_NOTE ? "note" : "warning", text);
}

int mb_cmd_plan(int argc, char **argv)
{
    bake_args a;
    int code = bake_args_parse(argc, argv, BAKE_CMD_PLAN, &a);
    if (code)
        return code == -1 ? 0 : code;
    mb_error err = {{0}};
    const mb_bake_options opts = a.opts;
    mb_mesh low = {0};
    mb_result r = bake_args_check_inputs(&a, 0, &err);
    if (r == MB_OK && a.low.path) {
        mb_load_options lo = {.require_uvs = 1, .uv_set = a.uv_set, .threads = a.opts.threads};
        r = mb_mesh_load(a.low.path, &lo, &low, &err);
    }
    unsigned char tiles[MB_UDIM_COUNT] = {0};
    if (r == MB_OK && a.udim && a.low.path)
        r = mb_udim_tiles_used(&low, a.low.path, 0, tiles, &err);
    mb_bake_plan plan;
    if (r == MB_OK && a.udim && a.low.path)
        r = plan_tiles(&low, &opts, tiles, &plan, &err);
    else if (r == MB_OK)
        r = mb_bake_plan_passes(a.low.path ? &low : NULL, &opts, &plan, &err);
    /* Bake groups: the high poly is read for its part names, and the pairs are listed. */
    mb_mesh high = {0};
    json_t *groups_json = NULL;
    if (r == MB_OK && a.groups == MB_JOB_GROUPS_NAME && plan.needs_high && a.low.path && a.high.path) {
        mb_load_options ho = {.threads = a.opts.threads, .skip_uvs = 1};
        bake_job_view v;
        bake_args_job(&a, &v);
        v.o.log = plan_warning;
        if ((r = mb_mesh_load(a.high.path, &ho, &high, &err)) == MB_OK)
            r = mb_job_groups_plan(&v.o, &low, &high, &groups_json, &err);
    }
    if (r == MB_OK) {
        if (a.json) {
            code = print_json(&a, &plan, a.low.path != NULL, tiles, groups_json);
        } else {
            print_text(&a, &plan, a.low.path != NULL, tiles);
            if (groups_json)
                print_groups(groups_json);
        }
    }
    json_decref(groups_json);
    mb_mesh_free(&high);
    mb_mesh_free(&low);
    bake_args_free(&a);
    return r == MB_OK ? code : mb_cli_fail(CMD, r, &err);
}
