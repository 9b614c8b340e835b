/* report_json.c - report.json, one function per section. */
#define _POSIX_C_SOURCE 200809L
#include "maskbake/report.h"

#include "core/files.h"

#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* A section adds its keys to the root object; returns 0 when jansson ran out of memory. */
typedef int (*report_section_fn)(json_t *root, const mb_report *r);

static int set(json_t *obj, const char *key, json_t *value)
{
    return value && json_object_set_new(obj, key, value) == 0;
}

static json_t *count(uint64_t v) { return json_integer((json_int_t)v); }

/* A distance, or null when unlimited. */
static json_t *distance(double d) { return isfinite(d) ? json_real(d) : json_null(); }

static json_t *path_or_null(const char *p) { return p ? json_string(p) : json_null(); }

/* The seed as a JSON integer; jansson's integers are signed 64-bit, so a seed of 2^63 or more
 * (valid: seeds span 0..2^64-1) is written as its decimal string rather than as a negative. */
static json_t *seed_json(uint64_t seed)
{
    char text[24];
    if (seed <= (uint64_t)INT64_MAX)
        return count(seed);
    snprintf(text, sizeof text, "%llu", (unsigned long long)seed);
    return json_string(text);
}

static int section_identity(json_t *root, const mb_report *r)
{
    return set(root, "version", json_string(MB_VERSION_STRING)) &&
           set(root, "seed", seed_json(r->stats->seed)) && set(root, "threads", json_integer(r->stats->threads));
}

static int section_texels(json_t *root, const mb_report *r)
{
    const mb_bake_stats *s = r->stats;
    return set(root, "texels", count(s->texels)) &&
           set(root, "covered_texels", count(s->covered_texels)) &&
           set(root, "miss_texels", count(s->miss_texels)) &&
           set(root, "overlap_texels", count(s->overlap_texels)) &&
           set(root, "ao_zero_texels", count(s->ao_zero_texels));
}

/* How the projection went: samples projected, those that met the high poly, those that met a
 * back face; triangles clipped at the UV square; cage vertices not outside the low poly. */
static int section_projection(json_t *root, const mb_report *r)
{
    const mb_bake_stats *s = r->stats;
    return set(root, "projection_samples", count(s->projection_samples)) &&
           set(root, "projection_hits", count(s->projection_hits)) &&
           set(root, "backface_hits", count(s->backface_hits)) &&
           set(root, "inside_out_triangles", count(s->inside_out_triangles)) &&
           set(root, "outside_in_disagreements", count(s->outside_in_disagreements)) &&
           set(root, "uv_clipped_triangles", count(s->uv_clipped_triangles)) &&
           set(root, "cage_vertices_not_enclosing", count(s->cage_vertices_not_enclosing));
}

static int section_rays(json_t *root, const mb_report *r)
{
    json_t *rays = json_object();
    return set(root, "rays", rays) && set(rays, "projection", count(r->stats->rays_projection)) &&
           set(rays, "ao", count(r->stats->rays_ao)) && set(rays, "thickness", count(r->stats->rays_thickness));
}

static int section_seconds(json_t *root, const mb_report *r)
{
    json_t *t = json_object();
    const mb_bake_stats *s = r->stats;
    return set(root, "seconds", t) && set(t, "load", json_real(r->seconds_load)) &&
           set(t, "scene_build", json_real(s->seconds_scene_build)) &&
           set(t, "bake", json_real(s->seconds_bake)) && set(t, "padding", json_real(s->seconds_padding)) &&
           set(t, "denoise", json_real(s->seconds_denoise)) &&
           set(t, "write", json_real(r->seconds_write)) && set(t, "total", json_real(r->seconds_total));
}

static int section_memory(json_t *root, const mb_report *r)
{
    return set(root, "peak_rss_bytes", count(r->peak_rss_bytes));
}

static int section_files(json_t *root, const mb_report *r)
{
    json_t *in = json_object(), *out = json_array();
    if (!set(root, "inputs", in) || !set(root, "outputs", out))
        return 0;
    if (!set(in, "low", path_or_null(r->low)) || !set(in, "high", path_or_null(r->high)) ||
        !set(in, "cage", path_or_null(r->cage)))
        return 0;
    for (int i = 0; i < r->output_count; ++i)
        if (json_array_append_new(out, json_string(r->outputs[i])) != 0)
            return 0;
    return 1;
}

/* A source as report.json states it: a constant as its number, anything else as its text. */
static json_t *source_json(const mb_source_expr *e, mb_transform transform)
{
    float v;
    if (mb_source_is_constant(e, &v))
        return json_real(transform == MB_XF_ONE_MINUS ? 1.0 - (double)v : (double)v);
    if (transform != MB_XF_ONE_MINUS)
        return json_string(e->text ? e->text : "");
    char text[1100];
    snprintf(text, sizeof text, "invert(%.1000s)", e->text ? e->text : "");
    return json_string(text);
}

/* Each packed image: its file, layout and what every slot holds. */
static json_t *images_json(const mb_report *r)
{
    json_t *list = json_array();
    for (int i = 0; list && i < r->image_count; ++i) {
        const mb_output *o = &r->images[i];
        json_t *item = json_object(), *slots = json_object();
        if (!item || !slots || json_array_append_new(list, item) != 0 || !set(item, "file", json_string(o->name)) ||
            !set(item, "layout", json_string(o->layout.name)) || !set(item, "channels", slots)) {
            json_decref(slots);
            json_decref(list);
            return NULL;
        }
        for (int c = 0; c < o->layout.channel_count; ++c) {
            mb_transform xf;
            float k;
            const mb_source_expr *e = mb_output_slot_source(o, c, r->channels, &xf, &k);
            const char key[2] = {"rgba"[c], 0};
            if (!set(slots, key, e ? source_json(e, xf) : json_real(k))) {
                json_decref(list);
                return NULL;
            }
        }
    }
    return list;
}

/* "mask.png:G orm.png:R" - every output slot whose source reads one of the signals. */
void mb_report_slots_reading(const mb_output *outputs, int output_count, const mb_channel_sources *channels,
                             mb_signal_set signals, char *text, size_t n, json_t *list)
{
    text[0] = 0;
    size_t used = 0;
    for (int i = 0; i < output_count; ++i) {
        const mb_output *o = &outputs[i];
        char slots[5] = "";
        int k = 0;
        for (int c = 0; c < o->layout.channel_count; ++c) {
            mb_transform xf;
            float constant;
            const mb_source_expr *e = mb_output_slot_source(o, c, channels, &xf, &constant);
            if (e && (e->signals & signals))
                slots[k++] = "RGBA"[c];
        }
        slots[k] = 0;
        if (!k)
            continue;
        char item[300];
        snprintf(item, sizeof item, "%s:%s", o->name, slots);
        if (list)
            json_array_append_new(list, json_string(item));
        int w = snprintf(text + used, n - used, "%s%s", used ? " " : "", item);
        if (w > 0 && (size_t)w < n - used)
            used += (size_t)w;
    }
}

/* Each pass that ran: what it cost, and (with the plan) the output channels that needed it. */
static int section_passes(json_t *root, const mb_report *r)
{
    json_t *passes = json_array();
    if (!set(root, "passes", passes))
        return 0;
    for (int i = 0; i < r->stats->pass_count; ++i) {
        const mb_pass_stats *p = &r->stats->passes[i];
        json_t *o = json_object();
        if (json_array_append_new(passes, o) != 0 || !set(o, "name", json_string(p->name)) ||
            !set(o, "rays", count(p->rays)) || !set(o, "texels", count(p->texels)) ||
            !set(o, "seconds", json_real(p->seconds)))
            return 0;
        for (int k = 0; r->plan && k < r->plan->pass_count; ++k) {
            if (strcmp(r->plan->passes[k].name, p->name))
                continue;
            json_t *needed = json_array();
            char text[2048];
            mb_report_slots_reading(r->images, r->image_count, r->channels, r->plan->passes[k].needed_by, text,
                                    sizeof text, needed);
            if (!set(o, "needed_by", needed))
                return 0;
            break;
        }
    }
    return 1;
}

static int section_options(json_t *root, const mb_report *r)
{
    const mb_bake_stats *s = r->stats;
    json_t *o = json_object(), *ch = json_object();
    if (!set(root, "options", o))
        return 0;
    int ok = set(o, "width", json_integer(s->width)) && set(o, "height", json_integer(s->height)) &&
             set(o, "samples", json_integer(s->samples)) &&
             set(o, "sampler", json_string(mb_sampler_name(s->sampler))) &&
             set(o, "ao_distance", distance(s->ao_distance)) &&
             set(o, "ray_front", distance(s->ray_front)) && set(o, "ray_back", distance(s->ray_back)) &&
             set(o, "supersample", json_integer(s->supersample)) &&
             set(o, "footprint_samples", json_integer(s->footprint_samples)) &&
             set(o, "padding", s->padding == MB_PADDING_INFINITE ? json_string("inf")
                               : json_integer(s->padding == MB_PADDING_NONE ? 0 : s->padding)) &&
             set(o, "tile_size", json_integer(s->tile_size)) &&
             set(o, "floor", json_boolean(r->options->floor)) &&
             set(o, "backface", json_string(s->backface == MB_BACKFACE_IGNORE ? "ignore"
                                            : s->backface == MB_BACKFACE_KEEP ? "keep"
                                            : s->backface == MB_BACKFACE_FLIP ? "flip" : "auto")) &&
             set(o, "projection", json_string(s->projection == MB_PROJECTION_CAGE_FIRST ? "cage-first" : "nearest")) &&
             set(o, "bvh", json_string(s->bvh == MB_BVH_LOW ? "low" : s->bvh == MB_BVH_HIGH ? "high" : "medium")) &&
             set(o, "uv_wrap", json_string(s->uv_wrap == MB_UV_WRAP_CLIP ? "clip" : "repeat")) &&
             set(o, "denoise", json_string(s->denoise == MB_DENOISE_ON ? "on" : "off")) &&
             set(o, "base_smoothness", r->base_smoothness < 0 ? json_null() : json_real(r->base_smoothness)) &&
             set(o, "normal_convention",
                 json_string(r->normal_convention == MB_NORMAL_DIRECTX ? "directx" : "opengl")) &&
             set(o, "max_miss", json_real(r->max_miss)) && set(o, "channels", ch) &&
             set(o, "outputs", images_json(r));
    for (int c = 0; ok && c < MB_CH_COUNT; ++c)
        ok = set(ch, mb_channel_name((mb_channel)c), source_json(&r->channels->source[c], MB_XF_IDENTITY));
    return ok;
}

/* root[key]: an array of the count strings of list. */
static int string_list(json_t *root, const char *key, const char *const *list, int count)
{
    json_t *a = json_array();
    if (!set(root, key, a))
        return 0;
    for (int i = 0; i < count; ++i)
        if (json_array_append_new(a, json_string(list[i])) != 0)
            return 0;
    return 1;
}

/* What the user was told: the bake's notes and the loaders' warnings about the input files. */
static int section_notes(json_t *root, const mb_report *r)
{
    return string_list(root, "notes", r->notes, r->note_count) &&
           string_list(root, "input_warnings", r->input_warnings, r->input_warning_count);
}

/* Adaptive sampling (only when it ran): the settings, rays per valid texel (mean, p50, p99,
 * max and a histogram by count: every texel stops at a power of two) and the half-widths
 * reached, with how many texels stopped at samples_max above the target. */
static int section_adaptive(json_t *root, const mb_report *r)
{
    const mb_bake_stats *s = r->stats;
    const mb_bake_result *res = r->result;
    if (!(s->ao_error > 0) || !res || !res->ao_rays)
        return 1;
    enum { BINS = 21 }; /* 2^0 .. 2^20 rays */
    uint64_t bins[BINS] = {0}, valid = 0, above = 0;
    double rays = 0, half = 0, half_max = 0;
    for (uint64_t i = 0; i < s->texels; ++i) {
        if (!res->coverage[i] || res->miss[i])
            continue;
        uint32_t n = (uint32_t)res->ao_rays[i];
        int b = 0;
        while (b + 1 < BINS && (1u << (b + 1)) <= n)
            ++b;
        ++bins[b];
        ++valid;
        rays += n;
        half += res->ao_error[i];
        half_max = fmax(half_max, res->ao_error[i]);
        above += res->ao_error[i] > s->ao_error;
    }
    /* The smallest count with at least q of the texels at or below it. */
    uint32_t quantile[2] = {0, 0}, most = 0;
    const double q[2] = {0.5, 0.99};
    for (int k = 0; k < 2; ++k) {
        uint64_t cum = 0;
        for (int b = 0; b < BINS; ++b) {
            cum += bins[b];
            if (valid && (double)cum >= q[k] * (double)valid) {
                quantile[k] = 1u << b;
                break;
            }
        }
    }
    json_t *a = json_object(), *per = json_object(), *hist = json_object(), *hw = json_object();
    if (!set(root, "adaptive", a) || !set(a, "ao_error", json_real(s->ao_error)) ||
        !set(a, "samples_min", json_integer(s->samples_min)) || !set(a, "samples_max", json_integer(s->samples_max)) ||
        !set(a, "rays_per_texel", per) || !set(a, "histogram", hist) || !set(a, "half_width", hw))
        return 0;
    for (int b = 0; b < BINS; ++b)
        if (bins[b]) {
            char key[16];
            snprintf(key, sizeof key, "%u", 1u << b);
            if (!set(hist, key, count(bins[b])))
                return 0;
            most = 1u << b;
        }
    return set(per, "mean", json_real(valid ? rays / (double)valid : 0)) &&
           set(per, "p50", json_integer(quantile[0])) && set(per, "p99", json_integer(quantile[1])) &&
           set(per, "max", json_integer(most)) && set(hw, "mean", json_real(valid ? half / (double)valid : 0)) &&
           set(hw, "max", json_real(half_max)) && set(hw, "texels_above_target", count(above));
}

/* --per-material and --udim only: each texture set (as "materials", or with --udim "tiles"),
 * its material, its tile, its counts and files. */
static int section_materials(json_t *root, const mb_report *r)
{
    if (!r->materials)
        return 1;
    json_t *list = json_array();
    if (!set(root, r->tiles ? "tiles" : "materials", list))
        return 0;
    for (int k = 0; k < r->material_count; ++k) {
        const mb_report_material *m = &r->materials[k];
        const mb_bake_stats *s = m->stats;
        json_t *o = json_object(), *files = json_array();
        if (json_array_append_new(list, o) != 0 || (m->udim && !set(o, "udim", json_integer(m->udim))) ||
            (m->name && (!set(o, "index", count(m->index)) || !set(o, "name", json_string(m->name)))) ||
            !set(o, "texels", count(s->texels)) ||
            !set(o, "covered_texels", count(s->covered_texels)) || !set(o, "miss_texels", count(s->miss_texels)) ||
            !set(o, "overlap_texels", count(s->overlap_texels)) ||
            !set(o, "coverage", json_real(s->texels ? (double)s->covered_texels / (double)s->texels : 0)) ||
            !set(o, "ray_front", distance(s->ray_front)) || !set(o, "ray_back", distance(s->ray_back)) ||
            !set(o, "outputs", files))
            return 0;
        for (int i = 0; i < m->output_count; ++i)
            if (json_array_append_new(files, json_string(m->outputs[i])) != 0)
                return 0;
    }
    return 1;
}

/* --groups name only: the groups, their parts and counts, as job/groups.c makes them. */
static int section_groups(json_t *root, const mb_report *r)
{
    return !r->groups || set(root, "groups", json_deep_copy(r->groups));
}

/* [x, y, z] */
static json_t *triple(const double v[3])
{
    json_t *a = json_array();
    for (int c = 0; c < 3; ++c)
        json_array_append_new(a, json_real(v[c]));
    return a;
}

/* What the signals that map scene units or regions to [0, 1] were mapped by, for each one baked:
 * HDRP's thickness remap and height Min/Max (or Amplitude/Base) are set from these. */
static int section_ranges(json_t *root, const mb_report *r)
{
    const mb_bake_stats *s = r->stats;
    const mb_signal_set sig = s->signals;
    if (!(sig & (MB_SIGNAL_BIT(MB_SIG_THICKNESS) | MB_SIGNAL_BIT(MB_SIG_HEIGHT) | MB_SIGNAL_BIT(MB_SIG_POSITION_X) |
                 MB_SIGNAL_BIT(MB_SIG_POSITION_Y) | MB_SIGNAL_BIT(MB_SIG_POSITION_Z) | MB_SIGNAL_BIT(MB_SIG_ID_R) |
                 MB_SIGNAL_BIT(MB_SIG_ID_G) | MB_SIGNAL_BIT(MB_SIG_ID_B))))
        return 1;
    json_t *ranges = json_object();
    if (!set(root, "ranges", ranges))
        return 0;
    if (sig & MB_SIGNAL_BIT(MB_SIG_THICKNESS)) {
        json_t *t = json_object();
        if (!set(ranges, "thickness", t) || !set(t, "distance", json_real(s->thickness_distance)))
            return 0;
    }
    if (sig & MB_SIGNAL_BIT(MB_SIG_HEIGHT)) {
        json_t *h = json_object();
        const double amplitude = s->height_max - s->height_min;
        if (!set(ranges, "height", h) || !set(h, "min", json_real(s->height_min)) ||
            !set(h, "max", json_real(s->height_max)) || !set(h, "amplitude", json_real(amplitude)) ||
            !set(h, "base", amplitude > 0 ? json_real(-s->height_min / amplitude) : json_real(0.5)) ||
            !set(h, "given", json_boolean(r->options->height_range_given)))
            return 0;
    }
    if (sig & (MB_SIGNAL_BIT(MB_SIG_POSITION_X) | MB_SIGNAL_BIT(MB_SIG_POSITION_Y) | MB_SIGNAL_BIT(MB_SIG_POSITION_Z))) {
        json_t *p = json_object();
        if (!set(ranges, "position", p) || !set(p, "min", triple(s->position_min)) ||
            !set(p, "max", triple(s->position_max)))
            return 0;
    }
    if (sig & (MB_SIGNAL_BIT(MB_SIG_ID_R) | MB_SIGNAL_BIT(MB_SIG_ID_G) | MB_SIGNAL_BIT(MB_SIG_ID_B))) {
        json_t *id = json_object(), *regions = json_array();
        if (!set(ranges, "id", id) || !set(id, "source", json_string(mb_id_source_name(s->id_source))) ||
            !set(id, "regions", regions))
            return 0;
        for (uint32_t k = 0; k < s->id_count; ++k) {
            float rgb[3];
            mb_id_color(k, rgb);
            char hex[8];
            snprintf(hex, sizeof hex, "#%02x%02x%02x", (unsigned)lrintf(rgb[0] * 255), (unsigned)lrintf(rgb[1] * 255),
                     (unsigned)lrintf(rgb[2] * 255));
            json_t *o = json_object(), *c = json_array();
            for (int i = 0; i < 3; ++i)
                json_array_append_new(c, json_real(rgb[i]));
            if (json_array_append_new(regions, o) != 0 || !set(o, "index", json_integer(k)) ||
                !set(o, "color", c) || !set(o, "hex", json_string(hex)) ||
                (k < (uint32_t)r->id_name_count && !set(o, "name", json_string(r->id_names[k]))))
                return 0;
        }
    }
    return 1;
}

static const report_section_fn sections[] = {
    section_identity, section_texels,    section_projection, section_rays,   section_passes,
    section_seconds,  section_memory,    section_files,      section_options, section_ranges,
    section_adaptive, section_materials, section_groups, section_notes,
};

void mb_report_lines_add(mb_report_lines *lines, const char *line)
{
    char **grown = realloc(lines->items, ((size_t)lines->count + 1) * sizeof *grown);
    if (!grown)
        return;
    lines->items = grown;
    if ((grown[lines->count] = strdup(line)))
        ++lines->count;
}

void mb_report_lines_free(mb_report_lines *lines)
{
    for (int i = 0; i < lines->count; ++i)
        free(lines->items[i]);
    free(lines->items);
    memset(lines, 0, sizeof *lines);
}

mb_result mb_report_write(const char *path, const mb_report *report, mb_error *err)
{
    json_t *root = json_object();
    int ok = root != NULL;
    for (size_t i = 0; ok && i < sizeof sections / sizeof sections[0]; ++i)
        ok = sections[i](root, report);
    if (!ok) {
        json_decref(root);
        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory building the report", path);
    }
    char tmp[4096];
    FILE *f = mb_temp_fopen(path, tmp, sizeof tmp, err);
    if (!f) {
        json_decref(root);
        return MB_ERR_OUTPUT;
    }
    errno = 0; /* a stale errno (isatty's ENOTTY) must not become the reason given */
    int bad = json_dumpf(root, f, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(10)) != 0;
    bad |= fputc('\n', f) == EOF;
    int e = bad ? errno : 0;
    bad |= fclose(f) != 0;
    json_decref(root);
    if (bad) {
        if (!e)
            e = errno;
        remove(tmp);
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: cannot write: %s", path, strerror(e));
    }
    return mb_commit_file(tmp, path, err);
}
