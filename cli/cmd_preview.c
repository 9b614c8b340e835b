/* cmd_preview.c - `maskbake preview DIR`: the preview sheet of an output folder of `maskbake
 * bake`, from the files its report.json lists (mb_preview_write in pack/preview.c). */
#define _XOPEN_SOURCE 700
#include "cli/cli.h"
#include "cli/preview_folder.h"
#include "maskbake/image.h"
#include "maskbake/preview.h"

#include <errno.h>
#include <getopt.h>
#include <jansson.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static const char *const cmd = "preview";

#define MAX_DIFFS MB_PREVIEW_FOLDER_MAX_DIFFS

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

enum { OPT_DIFF = MB_PREVIEW_FLAG_OWN, OPT_JSON };

int mb_cmd_preview(int argc, char **argv)
{
    static const struct option long_options[] = {
        {"out", required_argument, NULL, MB_PREVIEW_FLAG_OUT},  {"tile", required_argument, NULL, MB_PREVIEW_FLAG_TILE},
        {"diff", required_argument, NULL, OPT_DIFF},            {"low", required_argument, NULL, MB_PREVIEW_FLAG_LOW},
        {"force", no_argument, NULL, MB_PREVIEW_FLAG_FORCE},    {"json", no_argument, NULL, OPT_JSON},
        {"help", no_argument, NULL, 'h'},                       {NULL, 0, NULL, 0},
    };
    mb_preview_folder_flags fl = {NULL, NULL, MB_PREVIEW_DEFAULT_TILE, 0};
    const char *diffs[MAX_DIFFS];
    int diff_count = 0, json = 0, code = -1, c;
    optind = 1;
    opterr = 0;
    while (code < 0 && (c = getopt_long(argc, argv, ":h", long_options, NULL)) != -1) {
        if (mb_preview_folder_flag(cmd, c, optarg, &fl, &code))
            continue;
        switch (c) {
        case OPT_DIFF:
            if (diff_count == MAX_DIFFS)
                code = mb_cli_usage_error(cmd, "--diff: at most %d difference images", MAX_DIFFS);
            else
                diffs[diff_count++] = optarg;
            break;
        case OPT_JSON: json = 1; break;
        default: code = mb_cli_option_default(cmd, c, argv, print_help); break;
        }
    }
    if (code >= 0)
        return code;
    const char *dir = NULL;
    if ((code = mb_preview_folder_operand(cmd, argc, argv, optind, fl.low, &dir)) != 0)
        return code;
    mb_error err = {{0}};
    for (int i = 0; i < diff_count; ++i)
        if (!mb_cli_is_file(diffs[i])) {
            mb_error_set(&err, MB_ERR_INPUT, "%s: no such image (--diff)", diffs[i]);
            return mb_cli_fail(cmd, MB_ERR_INPUT, &err);
        }

    mb_preview_sheet *sheet = malloc(sizeof *sheet);
    char written[PATH_MAX];
    /* The sheet is committed through its folder's output set, as a file of the bake whose
     * report.json it draws, so the record stays true (maskbake/output.h). */
    mb_output_stage *stage = mb_output_stage_new("preview", "report.json", fl.force, MB_CLI_FORCE_HINT);
    mb_result r = sheet && stage ? MB_OK : mb_error_set(&err, MB_ERR_NOMEM, "out of memory");
    if (r == MB_OK) {
        mb_preview_folder_options po = {0};
        po.out = fl.out;
        po.tile = (int)fl.tile;
        po.low = fl.low;
        po.diffs = diffs;
        po.diff_count = diff_count;
        po.force = fl.force;
        po.warning = mb_cli_load_warning;
        po.warning_user = (void *)cmd;
        po.low_option = "--low";
        po.force_hint = MB_CLI_FORCE_HINT;
        po.stage = stage;
        r = mb_preview_folder(dir, &po, written, sheet, &err);
    }
    if (r == MB_OK)
        r = mb_output_stage_commit(stage, &err);
    mb_output_stage_free(stage);
    if (r == MB_OK) {
        if (json)
            print_json(written, sheet);
        else
            printf("%s: %d x %d, %d tiles\n", written, sheet->width, sheet->height, sheet->tile_count);
    }
    if (sheet)
        mb_preview_sheet_free(sheet);
    free(sheet);
    return r == MB_OK ? 0 : mb_cli_fail(cmd, r, &err);
}
