/* preview_folder.c - a bake folder's preview sheet from its report.json (maskbake/report.h):
 * the one piece `maskbake preview DIR`, `maskbake report` and a bake job's preview (on its
 * staging folder, before the files move into place) call. */
#define _XOPEN_SOURCE 700
#include "maskbake/report.h"

#include "maskbake/output.h"
#include "maskbake/image.h"

#include <errno.h>
#include <limits.h>
#include <stdarg.h>
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* What DIR's report.json says, as paths and labels for mb_preview_write: as many images as it
 * lists (capacity entries in each array). */
typedef struct report_view {
    int count, capacity;
    char (*paths)[PATH_MAX];
    const char **path_list;
    const char **layouts;
    const char **notes;                  /* 4 a path */
    char (*note_text)[MB_PREVIEW_TEXT];  /* 4 a path */
    char low[PATH_MAX];
    char title[MB_PREVIEW_TEXT];
    mb_uv_wrap uv_wrap;
} report_view;

static void report_view_free(report_view *v)
{
    if (v) {
        free(v->paths);
        free(v->path_list);
        free(v->layouts);
        free(v->notes);
        free(v->note_text);
    }
    free(v);
}

static int is_file(const char *path)
{
    struct stat st;
    return path && stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

/* A warning through the caller's callback (none: not said). */
static void warn(const mb_preview_folder_options *o, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

static void warn(const mb_preview_folder_options *o, const char *fmt, ...)
{
    if (!o->warning)
        return;
    char text[PATH_MAX + 256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    o->warning(o->warning_user, text);
}

static const char *base_name(const char *path)
{
    const char *slash = strrchr(path, '/');
    return slash ? slash + 1 : path;
}

/* The note of one channel: a constant, or the source's text unless it only repeats the
 * channel's own name (mask.png G baked from "ao"). */
static const char *channel_note(json_t *value, const char *plain_name, char *buf, size_t size)
{
    if (json_is_number(value)) {
        snprintf(buf, size, "constant %g", json_number_value(value));
        return buf;
    }
    const char *text = json_string_value(value);
    if (!text || !*text || (plain_name && !strcmp(text, plain_name)))
        return NULL;
    snprintf(buf, size, "%s", text);
    return buf;
}

/* The channel sources of image i: options.outputs[{file, layout, channels {r g b a}}] when the
 * report has them, else options.channels {name: source} through the layout of the file name. */
static void describe_channels(report_view *v, int i, json_t *options)
{
    const char *name = base_name(v->paths[i]);
    const mb_layout *layout = NULL;
    mb_preview_role role = mb_preview_role_of(name, &layout, NULL);
    json_t *slots = NULL, *entry;
    size_t k;
    json_array_foreach(json_object_get(options, "outputs"), k, entry) {
        const char *file = json_string_value(json_object_get(entry, "file"));
        if (file && !strcmp(base_name(file), name)) {
            slots = json_object_get(entry, "channels");
            v->layouts[i] = json_string_value(json_object_get(entry, "layout"));
            if (v->layouts[i])
                layout = mb_layout_find(v->layouts[i]);
            break;
        }
    }
    json_t *channels = json_object_get(options, "channels");
    if (role != MB_PREVIEW_MAP || (!slots && !channels))
        return;
    const char *dot = strrchr(name, '.');
    char stem[NAME_MAX + 1];
    snprintf(stem, sizeof stem, "%.*s", (int)(dot ? (size_t)(dot - name) : strlen(name)), name);
    for (int c = 0; c < 4; ++c) {
        const mb_layout_channel *lc = layout && c < layout->channel_count ? &layout->channels[c] : NULL;
        /* A source that only repeats the channel's name (or a one-channel file's stem, ao.exr's
         * "ao") says nothing new. */
        const char *plain = lc ? (lc->transform == MB_XF_IDENTITY ? mb_channel_name(lc->source) : NULL) : stem;
        char *buf = v->note_text[4 * i + c];
        json_t *value = NULL;
        if (slots) {
            const char key[2] = {"rgba"[c], 0};
            value = json_object_get(slots, key);
        } else if (lc) {
            value = json_object_get(channels, mb_channel_name(lc->source));
            if (lc->transform == MB_XF_ONE_MINUS && json_is_number(value)) {
                snprintf(buf, MB_PREVIEW_TEXT, "constant %g", 1.0 - json_number_value(value));
                v->notes[4 * i + c] = buf;
                continue;
            }
            if (lc->transform == MB_XF_ONE_MINUS && json_is_string(value)) {
                snprintf(buf, MB_PREVIEW_TEXT, "invert(%s)", json_string_value(value));
                v->notes[4 * i + c] = buf;
                continue;
            }
        }
        v->notes[4 * i + c] = value ? channel_note(value, plain, buf, MB_PREVIEW_TEXT) : NULL;
    }
}

/* Reads DIR/report.json into v (the json stays alive in *root for the layout names). */
static mb_result read_report(const char *dir, const char *title_dir, const mb_preview_folder_options *o, report_view *v,
                             json_t **root,
                             mb_error *err)
{
    char path[PATH_MAX];
    if (snprintf(path, sizeof path, "%s/report.json", dir) >= (int)sizeof path)
        return mb_error_set(err, MB_ERR_USAGE, "%s: path too long", dir);
    if (!is_file(path))
        return mb_error_set(err, MB_ERR_INPUT, "%s: no such file (is %s the --out folder of a bake?)", path, dir);
    json_error_t je;
    *root = json_load_file(path, 0, &je);
    if (!*root)
        return mb_error_set(err, MB_ERR_INPUT, "%s: line %d: %s", path, je.line, je.text);
    json_t *outputs = json_object_get(*root, "outputs");
    if (!json_is_string(json_object_get(*root, "version")) || !json_is_array(outputs))
        return mb_error_set(err, MB_ERR_INPUT, "%s: not a maskbake report (no \"version\" and \"outputs\")", path);
    json_t *options = json_object_get(*root, "options"), *item;
    const size_t n_out = json_array_size(outputs) ? json_array_size(outputs) : 1;
    v->capacity = (int)json_array_size(outputs);
    v->paths = calloc(n_out, sizeof *v->paths);
    v->path_list = calloc(n_out, sizeof *v->path_list);
    v->layouts = calloc(n_out, sizeof *v->layouts);
    v->notes = calloc(4 * n_out, sizeof *v->notes);
    v->note_text = calloc(4 * n_out, sizeof *v->note_text);
    if (!v->paths || !v->path_list || !v->layouts || !v->notes || !v->note_text)
        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for %zu outputs", path, n_out);
    size_t k;
    json_array_foreach(outputs, k, item) {
        const char *out = json_string_value(item);
        if (!out || mb_preview_role_of(out, NULL, NULL) == MB_PREVIEW_NONE)
            continue;
        char *p = v->paths[v->count];
        if (snprintf(p, PATH_MAX, "%s/%s", dir, base_name(out)) >= PATH_MAX)
            return mb_error_set(err, MB_ERR_USAGE, "%s: path too long", dir);
        if (!is_file(p)) {
            warn(o, "%s: listed in report.json but missing; left out", p);
            continue;
        }
        v->path_list[v->count] = p;
        describe_channels(v, v->count, options);
        ++v->count;
    }
    const char *low = json_string_value(json_object_get(json_object_get(*root, "inputs"), "low"));
    snprintf(v->low, sizeof v->low, "%s", low ? low : "");
    const char *wrap = json_string_value(json_object_get(options, "uv_wrap"));
    v->uv_wrap = wrap && !strcmp(wrap, "clip") ? MB_UV_WRAP_CLIP : MB_UV_WRAP_REPEAT;
    json_t *w = json_object_get(options, "width"), *h = json_object_get(options, "height");
    json_t *texels = json_object_get(*root, "texels"), *covered = json_object_get(*root, "covered_texels");
    json_t *misses = json_object_get(*root, "miss_texels");
    int n = snprintf(v->title, sizeof v->title, "%s", title_dir);
    if (json_is_integer(w) && json_is_integer(h) && n < (int)sizeof v->title)
        n += snprintf(v->title + n, sizeof v->title - n, "   %lld x %lld", json_integer_value(w),
                      json_integer_value(h));
    if (json_is_integer(texels) && json_is_integer(covered) && json_integer_value(texels) > 0 &&
        n < (int)sizeof v->title)
        n += snprintf(v->title + n, sizeof v->title - n, "   %lld texels covered (%.1f%%)",
                      json_integer_value(covered),
                      100.0 * (double)json_integer_value(covered) / (double)json_integer_value(texels));
    if (json_is_integer(misses) && n < (int)sizeof v->title)
        snprintf(v->title + n, sizeof v->title - n, "   %lld missed", json_integer_value(misses));
    return MB_OK;
}

mb_result mb_preview_folder(const char *dir, const mb_preview_folder_options *opts, char *out_path,
                            mb_preview_sheet *sheet, mb_error *err)
{
    static const mb_preview_folder_options defaults;
    const mb_preview_folder_options *o = opts ? opts : &defaults;
    if (sheet)
        memset(sheet, 0, sizeof *sheet);
    if (o->diff_count < 0 || o->diff_count > MB_PREVIEW_FOLDER_MAX_DIFFS)
        return mb_error_set(err, MB_ERR_USAGE, "preview: at most %d difference images", MB_PREVIEW_FOLDER_MAX_DIFFS);
    report_view *v = calloc(1, sizeof *v);
    json_t *root = NULL;
    char out_default[PATH_MAX], report_path[PATH_MAX];
    const char *out = o->out, *low = o->low_mesh ? NULL : o->low, *write_at = NULL;
    mb_result r = v ? read_report(dir, o->title_dir ? o->title_dir : dir, o, v, &root, err)
                    : mb_error_set(err, MB_ERR_NOMEM, "out of memory");
    if (r == MB_OK && !out && snprintf(out_default, sizeof out_default, "%s/preview.png", dir) >= (int)sizeof out_default)
        r = mb_error_set(err, MB_ERR_USAGE, "%s: path too long", dir);
    if (r == MB_OK) {
        out = out ? out : out_default;
        snprintf(report_path, sizeof report_path, "%s/report.json", dir);
        if (!o->low_mesh && !low && v->low[0] && is_file(v->low))
            low = v->low;
        for (const char *const *m = (const char *const[]){"model.gltf", "model.glb", NULL}; !o->low_mesh && !low && *m; ++m)
            if (snprintf(v->low, sizeof v->low, "%s/%s", dir, *m) < (int)sizeof v->low && is_file(v->low))
                low = v->low;
        if (!o->low_mesh && !low)
            warn(o, "no low poly found (report.json's inputs.low, %s/model.gltf): no UV wireframe; give one with %s", dir,
                 o->low_option ? o->low_option : "low");
        /* Never over what is read; an earlier sheet (or a bake's listed output) may be replaced. */
        const char **inputs = malloc(((size_t)v->count + (size_t)o->diff_count + 2) * sizeof *inputs);
        size_t n = 0;
        for (int i = 0; inputs && i < v->count; ++i)
            inputs[n++] = v->path_list[i];
        for (int i = 0; inputs && i < o->diff_count; ++i)
            inputs[n++] = o->diffs[i];
        if (inputs) {
            inputs[n++] = low;
            inputs[n++] = report_path;
        }
        const int replace = o->force || mb_image_is_preview_sheet(out);
        r = inputs ? mb_output_guard_check(inputs, n, &out, 1, replace, o->force_hint, NULL, err)
                   : mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory", dir);
        free(inputs);
        if (r == MB_OK && o->stage && (r = mb_output_stage_add(o->stage, out, replace, &write_at, err)) == MB_OK &&
            o->staged_path)
            snprintf(o->staged_path, PATH_MAX, "%s", write_at);
    }
    if (r == MB_OK) {
        mb_preview_options po = {0};
        po.tile = o->tile;
        po.title = v->title;
        po.low_mesh = o->low_mesh;
        po.low_path = low;
        po.uv_wrap = v->uv_wrap;
        po.layouts = v->layouts;
        po.notes = v->notes;
        po.diffs = o->diffs;
        po.diff_count = o->diff_count;
        po.planes = o->planes;
        po.plane_count = o->plane_count;
        r = mb_preview_write(write_at ? write_at : out, v->path_list, v->count, &po, sheet, err);
    }
    if (r == MB_OK && out_path)
        snprintf(out_path, PATH_MAX, "%s", out);
    json_decref(root);
    report_view_free(v);
    return r;
}

