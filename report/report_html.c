/* report_html.c - report.html of a bake's output folder (report/report_html.h): report.json's
 * figures as tables, the preview sheet and its tiles, and the bundled three.js view of the
 * model with every file it needs inlined. */
#define _XOPEN_SOURCE 700
#include "report/report_html.h"

#include "pack/image_oiio.h"
#include "core/files.h"

#include <errno.h>
#include <jansson.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* web/report.js bundled by esbuild into one IIFE at build time (CMake writes this array), when
 * the build has web/'s npm packages (MB_REPORT_3D=1); without them the page has no 3D view and
 * says so, and carries no model files (only the view reads them). */
#if MB_REPORT_3D
extern const unsigned char mb_report_bundle_js[];
extern const size_t mb_report_bundle_js_size;
#endif

/* The 3D view gets maps of at most this side: a 4096^2 map's PNG in base64 would make a page of
 * tens of megabytes that the browser decodes at full size, for a view a few hundred pixels wide. */
#define VIEW_MAX_SIDE 2048

static const char *base_name(const char *path)
{
    const char *slash = strrchr(path, '/');
    return slash ? slash + 1 : path;
}

void mb_html_escape(FILE *f, const char *text)
{
    for (const char *p = text ? text : ""; *p; ++p) {
        switch (*p) {
        case '<': fputs("&lt;", f); break;
        case '>': fputs("&gt;", f); break;
        case '&': fputs("&amp;", f); break;
        case '"': fputs("&quot;", f); break;
        case '\'': fputs("&#39;", f); break;
        default: fputc(*p, f);
        }
    }
}

int mb_html_is_maskbake_page(const char *path)
{
    char head[513];
    FILE *f = fopen(path, "rb");
    if (!f)
        return 0;
    const size_t n = fread(head, 1, sizeof head - 1, f);
    fclose(f);
    head[n] = 0;
    return strstr(head, MB_HTML_GENERATOR) != NULL;
}

/* ---------------------------------------------------------------- files */

/* A whole file in memory (caller frees *data). */
static mb_result read_whole(const char *path, unsigned char **data, size_t *size, mb_error *err)
{
    *data = NULL;
    *size = 0;
    FILE *f = fopen(path, "rb");
    if (!f)
        return mb_error_set(err, MB_ERR_INPUT, "%s: cannot read: %s", path, strerror(errno));
    size_t cap = 1 << 16, n = 0;
    unsigned char *buf = malloc(cap);
    while (buf) {
        n += fread(buf + n, 1, cap - n, f);
        if (n < cap)
            break;
        unsigned char *grown = realloc(buf, cap * 2);
        if (!grown) {
            free(buf);
            buf = NULL;
            break;
        }
        buf = grown;
        cap *= 2;
    }
    int bad = ferror(f);
    fclose(f);
    if (!buf)
        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory", path);
    if (bad) {
        free(buf);
        return mb_error_set(err, MB_ERR_INPUT, "%s: read failed", path);
    }
    *data = buf;
    *size = n;
    return MB_OK;
}

static void put_base64(FILE *f, const unsigned char *d, size_t n)
{
    static const char digits[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    char quad[4];
    for (size_t i = 0; i < n; i += 3) {
        const unsigned v = (unsigned)d[i] << 16 | (i + 1 < n ? (unsigned)d[i + 1] << 8 : 0) |
                           (i + 2 < n ? (unsigned)d[i + 2] : 0);
        quad[0] = digits[v >> 18 & 63];
        quad[1] = digits[v >> 12 & 63];
        quad[2] = i + 1 < n ? digits[v >> 6 & 63] : '=';
        quad[3] = i + 2 < n ? digits[v & 63] : '=';
        fwrite(quad, 1, 4, f);
    }
}

#if MB_REPORT_3D
static const char *mime_of(const char *name)
{
    const char *dot = strrchr(name, '.');
    if (!dot)
        return "application/octet-stream";
    if (!strcmp(dot, ".png"))
        return "image/png";
    if (!strcmp(dot, ".jpg") || !strcmp(dot, ".jpeg"))
        return "image/jpeg";
    if (!strcmp(dot, ".gltf"))
        return "model/gltf+json";
    if (!strcmp(dot, ".glb"))
        return "model/gltf-binary";
    return "application/octet-stream";
}
#endif

/* The relative URI of item, percent-decoded, when it names a file beside the glTF (data: and
 * other scheme URIs, and paths into other folders, are not): 1 and the name in out, else 0. */
static int referenced_file(json_t *item, char out[NAME_MAX + 1])
{
    const char *uri = json_string_value(json_object_get(item, "uri"));
    if (!uri || strchr(uri, ':') || strchr(uri, '/'))
        return 0;
    size_t o = 0;
    for (const char *p = uri; *p && o < NAME_MAX; ++p) {
        unsigned code;
        if (*p == '%' && sscanf(p + 1, "%2x", &code) == 1 && code) {
            out[o++] = (char)code;
            p += 2;
        } else {
            out[o++] = *p;
        }
    }
    out[o] = 0;
    return o && strcmp(out, ".") && strcmp(out, "..");
}

/* The JSON chunk of a GLB (bytes), parsed, or NULL. */
static json_t *glb_json(const unsigned char *d, size_t n)
{
    if (n < 20 || memcmp(d, "glTF", 4) || memcmp(d + 16, "JSON", 4))
        return NULL;
    const size_t len = (size_t)d[12] | (size_t)d[13] << 8 | (size_t)d[14] << 16 | (size_t)d[15] << 24;
    if (len > n - 20)
        return NULL;
    return json_loadb((const char *)d + 20, len, 0, NULL);
}

/* One file of the page's model. */
typedef struct embedded_file {
    char name[NAME_MAX + 1];
    unsigned char *data;
    size_t size;
} embedded_file;

/* The model's files, as many as it references. */
typedef struct embedded {
    int count, capacity;
    embedded_file *files;
} embedded;

static void embedded_free(embedded *e)
{
    for (int i = 0; i < e->count; ++i)
        free(e->files[i].data);
    free(e->files);
}

/* A PNG map larger than VIEW_MAX_SIDE, resampled to fit it (aspect kept; OIIO's lanczos3,
 * clamped) and encoded as an 8-bit PNG through a scratch file in scratch_dir that is removed
 * again; *data stays NULL for any other file (embedded as it is). */
static mb_result view_size_copy(const char *path, const char *name, const char *scratch_dir, unsigned char **data,
                                size_t *size, mb_error *err)
{
    *data = NULL;
    const char *dot = strrchr(name, '.');
    int w, h, c;
    if (!dot || strcmp(dot, ".png") || mb_image_info(path, &w, &h, &c, NULL, err) != MB_OK ||
        (w <= VIEW_MAX_SIDE && h <= VIEW_MAX_SIDE))
        return MB_OK; /* an unreadable header is left to the browser, which shows what it can */
    int fw, fh;
    mb_preview_fit(w, h, VIEW_MAX_SIDE, VIEW_MAX_SIDE, &fw, &fh);
    mb_image small = {0};
    mb_result r = mb_image_read_fit(path, fw, fh, MB_RESAMPLE_DEFAULT, &small, err);
    char scratch[PATH_MAX];
    if (r == MB_OK && snprintf(scratch, sizeof scratch, "%s/.maskbake-view-%ld-%s", scratch_dir, (long)getpid(),
                               name) >= (int)sizeof scratch)
        r = mb_error_set(err, MB_ERR_OUTPUT, "%s: path too long", scratch_dir);
    if (r == MB_OK) {
        for (size_t i = 0, n = (size_t)fw * (size_t)fh * (size_t)small.channels; i < n; ++i)
            small.pixels[i] = small.pixels[i] < 0.0f ? 0.0f : small.pixels[i] > 1.0f ? 1.0f : small.pixels[i];
        const mb_image_write_options wo = {MB_FORMAT_U8, 1, 0, 0, 0};
        if ((r = mb_image_write(scratch, &small, &wo, err)) == MB_OK)
            r = read_whole(scratch, data, size, err);
        remove(scratch);
    }
    mb_image_free(&small);
    return r;
}

static mb_result embed_file(embedded *e, const char *dir, const char *name, mb_error *err)
{
    for (int i = 0; i < e->count; ++i)
        if (!strcmp(e->files[i].name, name))
            return MB_OK;
    if (e->count == e->capacity) {
        const int capacity = e->capacity ? 2 * e->capacity : 16;
        embedded_file *grown = realloc(e->files, (size_t)capacity * sizeof *grown);
        if (!grown)
            return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for %d files to embed", dir, capacity);
        e->files = grown;
        e->capacity = capacity;
    }
    char path[PATH_MAX];
    if (snprintf(path, sizeof path, "%s/%s", dir, name) >= (int)sizeof path)
        return mb_error_set(err, MB_ERR_INPUT, "%s: path too long", dir);
    embedded_file *file = &e->files[e->count];
    memset(file, 0, sizeof *file);
    snprintf(file->name, sizeof file->name, "%s", name);
    mb_result r = view_size_copy(path, name, dir, &file->data, &file->size, err);
    if (r == MB_OK && !file->data)
        r = read_whole(path, &file->data, &file->size, err);
    if (r == MB_OK)
        ++e->count;
    return r;
}

/* The model the report lists (model.gltf or model.glb) and every file it references. The
 * model is entry 0 when there is one. */
static mb_result embed_model(embedded *e, const char *dir, json_t *report, mb_error *err)
{
    size_t i;
    json_t *item;
    json_array_foreach(json_object_get(report, "outputs"), i, item) {
        const char *name = base_name(json_string_value(item) ? json_string_value(item) : "");
        const char *dot = strrchr(name, '.');
        if (!dot || (strcmp(dot, ".gltf") && strcmp(dot, ".glb")))
            continue;
        mb_result r = embed_file(e, dir, name, err);
        if (r != MB_OK)
            return r;
        const embedded_file *model = &e->files[0];
        json_t *gltf = !strcmp(dot, ".glb") ? glb_json(model->data, model->size)
                                            : json_loadb((const char *)model->data, model->size, 0, NULL);
        if (!gltf)
            return mb_error_set(err, MB_ERR_INPUT, "%s/%s: not a glTF", dir, name);
        static const char *const arrays[] = {"buffers", "images"};
        char ref[NAME_MAX + 1];
        for (int k = 0; k < 2 && r == MB_OK; ++k) {
            size_t j;
            json_t *entry;
            json_array_foreach(json_object_get(gltf, arrays[k]), j, entry) {
                if (r == MB_OK && referenced_file(entry, ref))
                    r = embed_file(e, dir, ref, err);
            }
        }
        json_decref(gltf);
        return r;
    }
    return MB_OK;
}

/* ---------------------------------------------------------------- figures */

/* The JSON text of a value, as a data-value attribute carries it. */
static void put_value_attr(FILE *f, const char *key, json_t *v)
{
    char *text = json_dumps(v, JSON_ENCODE_ANY | JSON_REAL_PRECISION(10));
    fputs(" data-key=\"", f);
    mb_html_escape(f, key);
    fputs("\" data-value=\"", f);
    mb_html_escape(f, text ? text : "null");
    fputc('"', f);
    free(text);
}

/* 12,345,678 */
static void put_grouped(FILE *f, json_int_t v)
{
    char digits[32];
    snprintf(digits, sizeof digits, "%lld", (long long)(v < 0 ? -v : v));
    if (v < 0)
        fputc('-', f);
    const size_t len = strlen(digits);
    for (size_t i = 0; i < len; ++i) {
        if (i && (len - i) % 3 == 0)
            fputc(',', f);
        fputc(digits[i], f);
    }
}

/* A value readably: grouped integers, reals to 4 significant digits, strings escaped. */
static void put_readable(FILE *f, json_t *v)
{
    if (json_is_integer(v))
        put_grouped(f, json_integer_value(v));
    else if (json_is_real(v))
        fprintf(f, "%.4g", json_real_value(v));
    else if (json_is_string(v))
        mb_html_escape(f, json_string_value(v));
    else if (json_is_true(v) || json_is_false(v))
        fputs(json_is_true(v) ? "yes" : "no", f);
    else if (json_is_null(v))
        fputs("&mdash;", f);
    else {
        char *text = json_dumps(v, JSON_ENCODE_ANY | JSON_COMPACT);
        mb_html_escape(f, text ? text : "");
        free(text);
    }
}

/* report[a][b] (b may be NULL). */
static json_t *at(json_t *report, const char *a, const char *b)
{
    json_t *v = json_object_get(report, a);
    return b ? json_object_get(v, b) : v;
}

/* One table row: label, the figure (data-key = its report path), and a remark such as a share. */
static void figure_row(FILE *f, const char *label, const char *key, json_t *v, const char *unit, json_int_t of,
                       const char *of_what)
{
    if (!v)
        return;
    fputs("<tr><th>", f);
    mb_html_escape(f, label);
    fputs("</th><td class=\"num\"", f);
    put_value_attr(f, key, v);
    fputc('>', f);
    put_readable(f, v);
    if (unit)
        fprintf(f, " %s", unit);
    fputs("</td><td class=\"rem\">", f);
    if (of > 0 && json_is_number(v))
        fprintf(f, "%.2f%% of %s", 100.0 * json_number_value(v) / (double)of, of_what);
    fputs("</td></tr>\n", f);
}

static void figures_table(FILE *f, json_t *rep)
{
    const json_int_t texels = json_integer_value(at(rep, "texels", NULL));
    const json_int_t covered = json_integer_value(at(rep, "covered_texels", NULL));
    const json_int_t hits = json_integer_value(at(rep, "projection_hits", NULL));
    const json_int_t samples = json_integer_value(at(rep, "projection_samples", NULL));
    fputs("<section id=\"figures\"><h2>Figures</h2><table class=\"fig\">\n", f);
    figure_row(f, "texels", "texels", at(rep, "texels", NULL), NULL, 0, NULL);
    figure_row(f, "covered texels", "covered_texels", at(rep, "covered_texels", NULL), NULL, texels, "texels");
    figure_row(f, "missed texels", "miss_texels", at(rep, "miss_texels", NULL), NULL, covered, "covered");
    figure_row(f, "overlapping texels", "overlap_texels", at(rep, "overlap_texels", NULL), NULL, covered, "covered");
    figure_row(f, "projection samples", "projection_samples", at(rep, "projection_samples", NULL), NULL, 0, NULL);
    figure_row(f, "projection hits", "projection_hits", at(rep, "projection_hits", NULL), NULL, samples, "samples");
    figure_row(f, "back-face hits", "backface_hits", at(rep, "backface_hits", NULL), NULL, hits, "hits");
    figure_row(f, "hits not the outside-in first", "outside_in_disagreements",
               at(rep, "outside_in_disagreements", NULL), NULL, hits, "hits");
    figure_row(f, "inside-out triangles turned", "inside_out_triangles", at(rep, "inside_out_triangles", NULL), NULL, 0,
               NULL);
    figure_row(f, "UV-clipped triangles", "uv_clipped_triangles", at(rep, "uv_clipped_triangles", NULL), NULL, 0, NULL);
    figure_row(f, "cage vertices not enclosing", "cage_vertices_not_enclosing",
               at(rep, "cage_vertices_not_enclosing", NULL), NULL, 0, NULL);
    figure_row(f, "projection rays", "rays.projection", at(rep, "rays", "projection"), NULL, 0, NULL);
    figure_row(f, "AO rays", "rays.ao", at(rep, "rays", "ao"), NULL, 0, NULL);
    if (at(rep, "rays", "thickness"))
        figure_row(f, "thickness rays", "rays.thickness", at(rep, "rays", "thickness"), NULL, 0, NULL);
    static const char *const steps[] = {"load", "scene_build", "bake", "padding", "write", "total"};
    for (size_t i = 0; i < sizeof steps / sizeof *steps; ++i) {
        char key[64], label[64];
        snprintf(key, sizeof key, "seconds.%s", steps[i]);
        snprintf(label, sizeof label, "seconds: %s", steps[i]);
        figure_row(f, label, key, at(rep, "seconds", steps[i]), "s", 0, NULL);
    }
    figure_row(f, "peak memory", "peak_rss_bytes", at(rep, "peak_rss_bytes", NULL), "bytes", 0, NULL);
    figure_row(f, "threads", "threads", at(rep, "threads", NULL), NULL, 0, NULL);
    figure_row(f, "seed", "seed", at(rep, "seed", NULL), NULL, 0, NULL);
    fputs("</table></section>\n", f);
}

static void passes_table(FILE *f, json_t *rep)
{
    fputs("<section id=\"passes\"><h2>Passes</h2><p class=\"rem\">In plan order; seconds are thread-seconds "
          "summed over the workers.</p><table class=\"grid\"><tr><th>pass</th><th>needed by</th><th>rays</th>"
          "<th>texels</th><th>seconds</th></tr>\n", f);
    size_t i;
    json_t *p;
    json_array_foreach(at(rep, "passes", NULL), i, p) {
        char key[64];
        fputs("<tr><td class=\"name\"", f);
        snprintf(key, sizeof key, "passes.%zu.name", i);
        put_value_attr(f, key, json_object_get(p, "name"));
        fputc('>', f);
        mb_html_escape(f, json_string_value(json_object_get(p, "name")));
        fputs("</td><td class=\"needed\">", f);
        size_t k;
        json_t *slot;
        json_array_foreach(json_object_get(p, "needed_by"), k, slot) {
            fputs(k ? ", " : "", f);
            mb_html_escape(f, json_string_value(slot));
        }
        static const char *const cols[] = {"rays", "texels", "seconds"};
        for (int c = 0; c < 3; ++c) {
            json_t *v = json_object_get(p, cols[c]);
            fputs("</td><td class=\"num\"", f);
            snprintf(key, sizeof key, "passes.%zu.%s", i, cols[c]);
            if (v)
                put_value_attr(f, key, v);
            fputc('>', f);
            if (v)
                put_readable(f, v);
        }
        fputs("</td></tr>\n", f);
    }
    fputs("</table></section>\n", f);
}

/* Every key of an object as rows, nested objects and arrays with dotted keys. */
static void settings_rows(FILE *f, const char *prefix, json_t *v)
{
    if (json_is_object(v) || json_is_array(v)) {
        void *it = json_object_iter(v); /* NULL for an array */
        for (size_t i = 0; json_is_array(v) ? i < json_array_size(v) : it != NULL; ++i) {
            char key[256];
            json_t *item = json_array_get(v, i);
            if (it) {
                snprintf(key, sizeof key, "%s.%s", prefix, json_object_iter_key(it));
                item = json_object_iter_value(it);
                it = json_object_iter_next(v, it);
            } else {
                snprintf(key, sizeof key, "%s.%zu", prefix, i);
            }
            settings_rows(f, key, item);
        }
        return;
    }
    fputs("<tr><th>", f);
    mb_html_escape(f, strchr(prefix, '.') ? strchr(prefix, '.') + 1 : prefix);
    fputs("</th><td", f);
    put_value_attr(f, prefix, v);
    fputc('>', f);
    put_readable(f, v);
    fputs("</td></tr>\n", f);
}

static void settings_section(FILE *f, json_t *rep)
{
    fputs("<section id=\"settings\"><h2>Resolved settings</h2><table class=\"fig\">\n", f);
    settings_rows(f, "options", at(rep, "options", NULL));
    fputs("</table>", f);
    if (at(rep, "adaptive", NULL)) {
        fputs("<h3>Adaptive sampling</h3><table class=\"fig\">\n", f);
        settings_rows(f, "adaptive", at(rep, "adaptive", NULL));
        fputs("</table>", f);
    }
    if (at(rep, "ranges", NULL)) { /* what HDRP's thickness remap and height Min/Max are set from */
        fputs("<h3>Ranges</h3><table class=\"fig\">\n", f);
        settings_rows(f, "ranges", at(rep, "ranges", NULL));
        fputs("</table>", f);
    }
    fputs("<h3>Inputs</h3><table class=\"fig\">\n", f);
    settings_rows(f, "inputs", at(rep, "inputs", NULL));
    fputs("</table>", f);
    size_t i;
    json_t *note;
    json_array_foreach(at(rep, "notes", NULL), i, note) {
        fputs(i ? "" : "<h3>Notes</h3>", f);
        fputs("<p class=\"note\">", f);
        mb_html_escape(f, json_string_value(note));
        fputs("</p>\n", f);
    }
    fputs("</section>\n", f);
}

/* The channel tiles: crops of the sheet (one copy of it, a CSS variable), labelled as on it. */
static void channels_section(FILE *f, const mb_preview_sheet *sheet)
{
    fputs("<section id=\"channels\"><h2>Channels</h2><div class=\"tiles\">\n", f);
    /* Thumbnails at most 160 px: the sheet scaled as a background, each tile's rectangle shown. */
    const double s = sheet->tile > 160 ? 160.0 / sheet->tile : 1.0;
    for (int i = 0; i < sheet->tile_count; ++i) {
        const mb_preview_tile *t = &sheet->tiles[i];
        fprintf(f, "<figure class=\"tile\"><div class=\"crop\" style=\"width:%.0fpx;height:%.0fpx;"
                   "background-size:%.1fpx %.1fpx;background-position:-%.1fpx -%.1fpx\"></div><figcaption>",
                t->picture.width * s, t->picture.height * s, sheet->width * s, sheet->height * s,
                t->picture.x * s, t->picture.y * s);
        mb_html_escape(f, t->label);
        if (t->note[0]) {
            fputs("<br><span class=\"rem\">", f);
            mb_html_escape(f, t->note);
            fputs("</span>", f);
        }
        fputs("</figcaption></figure>\n", f);
    }
    fprintf(f, "</div></section>\n<section id=\"sheet\"><h2>Preview sheet</h2><div class=\"sheet\" "
               "style=\"width:%dpx;height:%dpx\" role=\"img\" aria-label=\"preview sheet\"></div></section>\n",
            sheet->width, sheet->height);
}

/* ---------------------------------------------------------------- the page */

static const char kStyle[] =
    "body{font:14px/1.4 system-ui,sans-serif;background:#1d1f21;color:#ddd;margin:0 auto;max-width:1400px;"
    "padding:16px}h1{font-size:20px;margin:0}h2{font-size:16px;margin:24px 0 8px;border-bottom:1px solid #444}"
    "h3{font-size:14px}.sub,.rem{color:#999}table{border-collapse:collapse}th,td{padding:2px 10px;"
    "text-align:left;vertical-align:top}td.num{text-align:right;font-variant-numeric:tabular-nums}"
    "table.grid td,table.grid th{border-bottom:1px solid #333}.tiles{display:flex;flex-wrap:wrap;gap:10px}"
    "figure{margin:0}figcaption{font-size:12px;max-width:160px}.crop,.sheet{background-image:var(--sheet);"
    "background-repeat:no-repeat}#view canvas{display:block;width:720px;height:480px;background:#333}"
    "#modes button{margin:0 6px 6px 0;padding:4px 10px;background:#333;color:#ddd;border:1px solid #555;"
    "cursor:pointer}#modes button.on{background:#4a6;color:#000}.note{color:#fc6}.layout{display:flex;"
    "flex-wrap:wrap;gap:24px}";

typedef struct page {
    const char *dir;
    json_t *report;
    embedded files;
    unsigned char *sheet_png;
    size_t sheet_size;
    const mb_preview_sheet *sheet;
    char folder[PATH_MAX];      /* the folder the report's outputs name */
} page;

static mb_result write_page(FILE *f, void *user, mb_error *err)
{
    (void)err;
    page *p = user;
    json_t *rep = p->report;
    const json_int_t w = json_integer_value(at(rep, "options", "width")),
                     h = json_integer_value(at(rep, "options", "height"));
    const char *folder = p->folder;
    fputs("<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n" MB_HTML_GENERATOR "\n<link rel=\"icon\" href=\"data:,\">\n<title>maskbake report: ", f);
    mb_html_escape(f, folder);
    fprintf(f, "</title>\n<style>%s", kStyle);
    if (p->sheet_png) {
        fputs(":root{--sheet:url(data:image/png;base64,", f);
        put_base64(f, p->sheet_png, p->sheet_size);
        fputs(")}", f);
    }
    fputs("</style></head><body>\n<h1>maskbake bake report</h1>\n<p class=\"sub\">", f);
    mb_html_escape(f, folder);
    fprintf(f, " &middot; %lld &times; %lld &middot; maskbake ", (long long)w, (long long)h);
    mb_html_escape(f, json_string_value(json_object_get(rep, "version")));
    fputs("</p>\n<div class=\"layout\"><div>", f);
    figures_table(f, rep);
    fputs("</div><div>", f);
#if MB_REPORT_3D
    fputs("<section id=\"view\"><h2>3D view</h2><div id=\"modes\">"
          "<button data-mode=\"full\" class=\"on\">full material</button>"
          "<button data-mode=\"ao\">AO only</button><button data-mode=\"roughness\">roughness only</button>"
          "<button data-mode=\"metallic\">metallic only</button></div>"
          "<canvas id=\"mb-canvas\" width=\"720\" height=\"480\"></canvas>"
          "<p id=\"view-status\" class=\"rem\">", f);
    fputs(p->files.count ? "loading the model&hellip;" : "no model.gltf or model.glb in this bake (add gltf to "
                                                         "--outputs)", f);
    fputs("</p></section>", f);
#else
    fputs("<section id=\"view\"><h2>3D view</h2><p id=\"view-status\" class=\"rem\">not included: this "
          "maskbake was built without web/'s npm packages (three.js), which the 3D view is bundled "
          "from (scripts/setup.sh installs them)</p></section>", f);
#endif
    fputs("</div></div>\n", f);
    passes_table(f, rep);
    if (p->sheet && p->sheet_png)
        channels_section(f, p->sheet);
    settings_section(f, rep);

    /* Data for the script: the report itself and the model's files, base64. "</" is escaped in
     * JSON (JSON_ESCAPE_SLASH), and base64 has no '<', so neither ends its script element. */
    fputs("<script type=\"application/json\" id=\"mb-report\">", f);
    json_dumpf(rep, f, JSON_COMPACT | JSON_ESCAPE_SLASH | JSON_REAL_PRECISION(10));
    fputs("</script>\n", f);
#if MB_REPORT_3D
    fputs("<script type=\"application/json\" id=\"mb-files\">{", f);
    for (int i = 0; i < p->files.count; ++i) {
        const embedded_file *file = &p->files.files[i];
        json_t *name = json_string(file->name);
        char *quoted = json_dumps(name, JSON_ENCODE_ANY | JSON_ESCAPE_SLASH);
        fprintf(f, "%s%s:{\"type\":\"%s\",\"data\":\"", i ? "," : "", quoted ? quoted : "\"\"",
                mime_of(file->name));
        put_base64(f, file->data, file->size);
        fputs("\"}", f);
        free(quoted);
        json_decref(name);
    }
    fputs("}</script>\n<script>", f);
    fwrite(mb_report_bundle_js, 1, mb_report_bundle_js_size, f);
    fputs("</script>\n", f);
#endif
    fputs("</body></html>\n", f);
    return MB_OK;
}

mb_result mb_report_html_write(const char *dir, const char *out_path, const char *sheet_path,
                               const mb_preview_sheet *sheet, mb_error *err)
{
    char path[PATH_MAX];
    if (snprintf(path, sizeof path, "%s/report.json", dir) >= (int)sizeof path)
        return mb_error_set(err, MB_ERR_INPUT, "%s: path too long", dir);
    json_error_t je;
    page p;
    memset(&p, 0, sizeof p);
    p.dir = dir;
    p.sheet = sheet;
    p.report = json_load_file(path, 0, &je);
    if (!p.report)
        return mb_error_set(err, MB_ERR_INPUT, "%s: %s", path, je.text);
    mb_result r = MB_OK;
    if (!json_is_string(json_object_get(p.report, "version")) || !json_is_array(json_object_get(p.report, "outputs")))
        r = mb_error_set(err, MB_ERR_INPUT, "%s: not a maskbake report (no \"version\" and \"outputs\")", path);
    if (MB_REPORT_3D && r == MB_OK)
        r = embed_model(&p.files, dir, p.report, err);
    if (r == MB_OK && sheet_path)
        r = read_whole(sheet_path, &p.sheet_png, &p.sheet_size, err);
    if (r == MB_OK) {
        /* The folder the report names (its outputs' folder), not the staging folder it is read from. */
        json_t *first = json_array_get(json_object_get(p.report, "outputs"), 0);
        const char *out = json_string_value(first);
        const char *slash = out ? strrchr(out, '/') : NULL;
        snprintf(p.folder, sizeof p.folder, "%.*s", slash ? (int)(slash - out) : 1, slash ? out : ".");
        r = mb_file_write_atomic(out_path, write_page, &p, err);
    }
    embedded_free(&p.files);
    free(p.sheet_png);
    json_decref(p.report);
    return r;
}
