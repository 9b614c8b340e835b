/* cmd_preview.c - `maskbake preview DIR`: the preview sheet of an output folder of `maskbake
 * bake`, from the files its report.json lists (mb_preview_write in pack/preview.c). */
#define _XOPEN_SOURCE 700
#include "cli/cli.h"
#include "cli/output_guard.h"
#include "pack/image_oiio.h"
#include "pack/preview.h"

#include <errno.h>
#include <getopt.h>
#include <jansson.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static const char *const cmd = "preview";

#define MAX_DIFFS 16

static void print_help(void)
{
    printf(
        "usage: maskbake preview DIR [--out FILE] [--tile N] [--diff FILE]... [--low MESH]\n"
        "                            [--force] [--json]\n"
        "\n"
        "Draws one sheet, DIR/preview.png, of the images a bake wrote into DIR (the outputs its\n"
        "report.json lists, found in DIR by name):\n"
        "  - every channel of every map as a labelled grey tile (mask.png R metallic, G ao,\n"
        "    B detail_mask, A smoothness; orm.png R ao, G roughness, B metallic; normal.png\n"
        "    R G B normal.x .y .z plus an RGB tile; detail.png as hdrp-detail); a second line\n"
        "    says what a channel was baked from when report.json records it (constant 0.5, ...);\n"
        "  - coverage (coverage.exr, grey) with the low poly's UV wireframe (cyan) and the ray\n"
        "    misses (miss.exr) in magenta: a miss anywhere under a sheet pixel marks it;\n"
        "  - heat maps of adaptive sampling (ao_rays.exr, ao_error.exr; inferno, 0 to the\n"
        "    largest value, which the label gives);\n"
        "  - any other image of the report, one tile per channel.\n"
        "Maps are downsampled with lanczos3 (enlarged with a box filter: texels stay square);\n"
        "4-channel PNGs are read with unassociated alpha.\n"
        "\n"
        "options:\n"
        "  --out FILE    the sheet (8-bit RGB; .png, .tif or .tga)             [DIR/preview.png]\n"
        "  --tile N      side of a tile's box in pixels, %d..%d                    [%d]\n"
        "  --diff FILE   add a difference image of `maskbake compare --diff` as a tile (repeat\n"
        "                for several, up to %d)\n"
        "  --low MESH    the mesh whose UV triangles are drawn [report.json's inputs.low when it\n"
        "                exists, else DIR/model.gltf or DIR/model.glb, else no wireframe]\n"
        "  --force       replace FILE even when it is not a sheet that maskbake wrote\n"
        "  --json        print the layout drawn as one JSON object: {\"path\", \"width\", \"height\",\n"
        "                \"tile\", \"tiles\": [{\"label\", \"note\", \"x\", \"y\", \"width\", \"height\"}]}\n"
        "                (x, y, width, height: the picture's rectangle in the sheet)\n"
        "  -h, --help    this text\n"
        "\n"
        "An existing FILE is replaced when it is a preview sheet (maskbake tags its sheets) or\n"
        "an output of the bake that report.json lists; otherwise --force is needed. FILE is\n"
        "never one of the images, meshes or report it reads.\n"
        "\n"
        "exit codes: 0 written, 2 usage, 3 DIR has no readable maskbake report.json or an image\n"
        "or mesh cannot be read, 4 the sheet cannot be written (or would replace a file\n"
        "without --force)\n",
        MB_PREVIEW_MIN_TILE, MB_PREVIEW_MAX_TILE, MB_PREVIEW_DEFAULT_TILE, MAX_DIFFS);
}

/* What DIR's report.json says, as paths and labels for mb_preview_write. */
typedef struct report_view {
    int count;
    char paths[MB_PREVIEW_MAX_IMAGES][PATH_MAX];
    const char *path_list[MB_PREVIEW_MAX_IMAGES];
    const char *layouts[MB_PREVIEW_MAX_IMAGES];
    const char *notes[MB_PREVIEW_MAX_IMAGES * 4];
    char note_text[MB_PREVIEW_MAX_IMAGES * 4][MB_PREVIEW_TEXT];
    char low[PATH_MAX];
    char title[MB_PREVIEW_TEXT];
    mb_uv_wrap uv_wrap;
} report_view;

static const char *base_name(const char *path)
{
    const char *slash = strrchr(path, '/');
    return slash ? slash + 1 : path;
}

static int is_file(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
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
static mb_result read_report(const char *dir, report_view *v, json_t **root, mb_error *err)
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
    size_t k;
    json_array_foreach(outputs, k, item) {
        const char *out = json_string_value(item);
        if (!out || mb_preview_role_of(out, NULL, NULL) == MB_PREVIEW_NONE)
            continue;
        if (v->count == MB_PREVIEW_MAX_IMAGES)
            return mb_error_set(err, MB_ERR_INPUT, "%s: lists more than %d images", path, MB_PREVIEW_MAX_IMAGES);
        char *p = v->paths[v->count];
        if (snprintf(p, PATH_MAX, "%s/%s", dir, base_name(out)) >= PATH_MAX)
            return mb_error_set(err, MB_ERR_USAGE, "%s: path too long", dir);
        if (!is_file(p)) {
            fprintf(stderr, "maskbake %s: warning: %s: listed in report.json but missing; left out\n", cmd, p);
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
    int n = snprintf(v->title, sizeof v->title, "%s", dir);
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

static void print_json(const char *path, const mb_preview_sheet *sh)
{
    json_t *root = json_object(), *tiles = json_array();
    json_object_set_new(root, "path", json_string(path));
    json_object_set_new(root, "width", json_integer(sh->width));
    json_object_set_new(root, "height", json_integer(sh->height));
    json_object_set_new(root, "tile", json_integer(sh->tile));
    json_object_set_new(root, "tiles", tiles);
    for (int i = 0; i < sh->tile_count; ++i) {
        const mb_preview_tile *t = &sh->tiles[i];
        json_array_append_new(tiles, json_pack("{s:s, s:s, s:i, s:i, s:i, s:i}", "label", t->label, "note",
                                               t->note, "x", t->picture.x, "y", t->picture.y, "width",
                                               t->picture.width, "height", t->picture.height));
    }
    json_dumpf(root, stdout, JSON_INDENT(2) | JSON_PRESERVE_ORDER);
    fputc('\n', stdout);
    json_decref(root);
}

enum { OPT_OUT = 256, OPT_TILE, OPT_DIFF, OPT_LOW, OPT_FORCE, OPT_JSON };

int mb_cmd_preview(int argc, char **argv)
{
    static const struct option long_options[] = {
        {"out", required_argument, NULL, OPT_OUT},   {"tile", required_argument, NULL, OPT_TILE},
        {"diff", required_argument, NULL, OPT_DIFF}, {"low", required_argument, NULL, OPT_LOW},
        {"force", no_argument, NULL, OPT_FORCE},     {"json", no_argument, NULL, OPT_JSON},
        {"help", no_argument, NULL, 'h'},            {NULL, 0, NULL, 0},
    };
    const char *out = NULL, *low = NULL, *diffs[MAX_DIFFS];
    int diff_count = 0, force = 0, json = 0, code = -1, c;
    long tile = MB_PREVIEW_DEFAULT_TILE;
    optind = 1;
    opterr = 0;
    while (code < 0 && (c = getopt_long(argc, argv, ":h", long_options, NULL)) != -1) {
        switch (c) {
        case OPT_OUT: out = optarg; break;
        case OPT_TILE:
            if (!mb_cli_parse_int(optarg, MB_PREVIEW_MIN_TILE, MB_PREVIEW_MAX_TILE, &tile))
                code = mb_cli_usage_error(cmd, "--tile: '%s' is not a whole number in %d..%d", optarg,
                                          MB_PREVIEW_MIN_TILE, MB_PREVIEW_MAX_TILE);
            break;
        case OPT_DIFF:
            if (diff_count == MAX_DIFFS)
                code = mb_cli_usage_error(cmd, "--diff: at most %d difference images", MAX_DIFFS);
            else
                diffs[diff_count++] = optarg;
            break;
        case OPT_LOW: low = optarg; break;
        case OPT_FORCE: force = 1; break;
        case OPT_JSON: json = 1; break;
        default: code = mb_cli_option_default(cmd, c, argv, print_help); break;
        }
    }
    if (code >= 0)
        return code;
    if (argc - optind != 1)
        return mb_cli_usage_error(cmd, "needs one output folder of 'maskbake bake' (%d arguments given)",
                                  argc - optind);
    const char *dir = argv[optind];
    mb_error err = {{0}};
    struct stat st;
    if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode)) {
        mb_error_set(&err, MB_ERR_INPUT, "%s: %s", dir, errno == ENOENT ? "no such folder" : "not a folder");
        return mb_cli_fail(cmd, MB_ERR_INPUT, &err);
    }
    for (int i = 0; i < diff_count; ++i)
        if (!is_file(diffs[i])) {
            mb_error_set(&err, MB_ERR_INPUT, "%s: no such image (--diff)", diffs[i]);
            return mb_cli_fail(cmd, MB_ERR_INPUT, &err);
        }
    if (low && !is_file(low)) {
        mb_error_set(&err, MB_ERR_INPUT, "%s: no such mesh (--low)", low);
        return mb_cli_fail(cmd, MB_ERR_INPUT, &err);
    }

    report_view *v = calloc(1, sizeof *v);
    json_t *root = NULL;
    char out_default[PATH_MAX], report_path[PATH_MAX];
    mb_result r = v ? read_report(dir, v, &root, &err) : mb_error_set(&err, MB_ERR_NOMEM, "out of memory");
    if (r == MB_OK && !out && snprintf(out_default, sizeof out_default, "%s/preview.png", dir) >= (int)sizeof out_default)
        r = mb_error_set(&err, MB_ERR_USAGE, "%s: path too long", dir);
    if (r == MB_OK) {
        out = out ? out : out_default;
        snprintf(report_path, sizeof report_path, "%s/report.json", dir);
        if (!low && v->low[0] && is_file(v->low))
            low = v->low;
        for (const char *const *m = (const char *const[]){"model.gltf", "model.glb", NULL}; !low && *m; ++m)
            if (snprintf(v->low, sizeof v->low, "%s/%s", dir, *m) < (int)sizeof v->low && is_file(v->low))
                low = v->low;
        if (!low)
            fprintf(stderr, "maskbake %s: warning: no low poly found (report.json's inputs.low, %s/model.gltf): "
                            "no UV wireframe; give one with --low\n", cmd, dir);
        /* Never over what is read; an earlier sheet (or a bake's listed output) may be replaced. */
        const char *inputs[MB_PREVIEW_MAX_IMAGES + MAX_DIFFS + 2];
        size_t n = 0;
        for (int i = 0; i < v->count; ++i)
            inputs[n++] = v->path_list[i];
        for (int i = 0; i < diff_count; ++i)
            inputs[n++] = diffs[i];
        inputs[n++] = low;
        inputs[n++] = report_path;
        r = mb_output_guard_check(inputs, n, &out, 1, force || mb_image_is_preview_sheet(out), &err);
    }
    mb_preview_sheet *sheet = r == MB_OK ? malloc(sizeof *sheet) : NULL;
    if (r == MB_OK && !sheet)
        r = mb_error_set(&err, MB_ERR_NOMEM, "out of memory");
    if (r == MB_OK) {
        mb_preview_options po = {0};
        po.tile = (int)tile;
        po.title = v->title;
        po.low_path = low;
        po.uv_wrap = v->uv_wrap;
        po.layouts = v->layouts;
        po.notes = v->notes;
        po.diffs = diffs;
        po.diff_count = diff_count;
        r = mb_preview_write(out, v->path_list, v->count, &po, sheet, &err);
    }
    if (r == MB_OK) {
        if (json)
            print_json(out, sheet);
        else
            printf("%s: %d x %d, %d tiles\n", out, sheet->width, sheet->height, sheet->tile_count);
    }
    free(sheet);
    json_decref(root);
    free(v);
    return r == MB_OK ? 0 : mb_cli_fail(cmd, r, &err);
}
