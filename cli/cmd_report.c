/* cmd_report.c - `maskbake report DIR`: report.html (report/report_html.c) for an output folder
 * of `maskbake bake`, with its preview sheet drawn (or redrawn) first by the code `maskbake
 * preview` uses, since the page shows the sheet and crops its channel tiles from it. */
#define _XOPEN_SOURCE 700
#include "cli/cli.h"
#include "maskbake/output.h"
#include "cli/preview_folder.h"
#include "maskbake/report.h"

#include <errno.h>
#include <getopt.h>
#include <jansson.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static const char *const cmd = "report";

#define MAX_LISTED 64 /* report.json outputs protected from --out */

static void print_help(void)
{
    printf(
        "usage: maskbake report DIR [--out FILE] [--tile N] [--low MESH] [--force]\n"
        "\n"
        "Writes DIR/report.html for an output folder of `maskbake bake`, as `bake --report-html`\n"
        "does: one file that opens offline, with report.json's figures (texels, coverage,\n"
        "misses, back-face hits, rays and seconds per pass and the channels that needed each,\n"
        "the resolved settings), the channel tiles and the preview sheet, and a 3D view of the\n"
        "model (model.gltf or model.glb) with the baked maps: full material, AO, roughness or\n"
        "metallic only. The model, its textures and the sheet are inside the page.\n"
        "DIR/preview.png is drawn first (as `maskbake preview DIR --tile N` draws it).\n"
        "\n"
        "options:\n"
        "  --out FILE    the page                                             [DIR/report.html]\n"
        "  --tile N      the sheet's tile side, %d..%d                             [%d]\n"
        "  --low MESH    the mesh whose UV wireframe the sheet draws (see maskbake preview)\n"
        "  --force       replace FILE (or preview.png) even when maskbake did not write it\n"
        "  -h, --help    this text\n"
        "\n"
        "exit codes: 0 written, 2 usage, 3 DIR has no readable maskbake report.json or a file\n"
        "it lists cannot be read, 4 the page or sheet cannot be written (or would replace a\n"
        "file without --force)\n",
        MB_PREVIEW_MIN_TILE, MB_PREVIEW_MAX_TILE, MB_PREVIEW_DEFAULT_TILE);
}

int mb_cmd_report(int argc, char **argv)
{
    static const struct option long_options[] = {
        {"out", required_argument, NULL, MB_PREVIEW_FLAG_OUT},  {"tile", required_argument, NULL, MB_PREVIEW_FLAG_TILE},
        {"low", required_argument, NULL, MB_PREVIEW_FLAG_LOW},  {"force", no_argument, NULL, MB_PREVIEW_FLAG_FORCE},
        {"help", no_argument, NULL, 'h'},                       {NULL, 0, NULL, 0},
    };
    mb_preview_folder_flags fl = {NULL, NULL, MB_PREVIEW_DEFAULT_TILE, 0};
    int code = -1, c;
    optind = 1;
    opterr = 0;
    while (code < 0 && (c = getopt_long(argc, argv, ":h", long_options, NULL)) != -1)
        if (!mb_preview_folder_flag(cmd, c, optarg, &fl, &code))
            code = mb_cli_option_default(cmd, c, argv, print_help);
    if (code >= 0)
        return code;
    const char *dir = NULL;
    if ((code = mb_preview_folder_operand(cmd, argc, argv, optind, fl.low, &dir)) != 0)
        return code;
    mb_error err = {{0}};
    char out_default[PATH_MAX], report_path[PATH_MAX], sheet_path[PATH_MAX];
    if (snprintf(out_default, sizeof out_default, "%s/report.html", dir) >= (int)sizeof out_default ||
        snprintf(report_path, sizeof report_path, "%s/report.json", dir) >= (int)sizeof report_path) {
        mb_error_set(&err, MB_ERR_USAGE, "%s: path too long", dir);
        return mb_cli_fail(cmd, MB_ERR_USAGE, &err);
    }
    const char *out = fl.out ? fl.out : out_default;
    /* The page reads the report, the files it lists (the maps, the model and its buffer) and the
     * sheet: never over one of them. The report's own page is the one file it may replace. */
    char (*listed)[PATH_MAX] = calloc(MAX_LISTED, sizeof *listed);
    const char *inputs[MAX_LISTED + 3];
    size_t n = 0;
    json_t *report = json_load_file(report_path, 0, NULL);
    size_t k;
    json_t *item;
    json_array_foreach(json_object_get(report, "outputs"), k, item) {
        const char *name = json_string_value(item) ? strrchr(json_string_value(item), '/') : NULL;
        name = name ? name + 1 : json_string_value(item);
        if (listed && name && n < MAX_LISTED && strcmp(name, "report.html") &&
            snprintf(listed[n], PATH_MAX, "%s/%s", dir, name) < PATH_MAX) {
            inputs[n] = listed[n];
            ++n;
        }
    }
    json_decref(report);
    inputs[n++] = report_path;
    inputs[n++] = fl.low;
    snprintf(sheet_path, sizeof sheet_path, "%s/preview.png", dir);
    inputs[n++] = sheet_path;
    const int replace = fl.force || mb_html_is_maskbake_page(out);
    mb_result r = listed ? mb_output_guard_check(inputs, n, &out, 1, replace, MB_CLI_FORCE_HINT, NULL, &err)
                         : mb_error_set(&err, MB_ERR_NOMEM, "out of memory");
    free(listed);
    /* The sheet and the page are committed together through their folders' output sets, as
     * files of the bake whose report.json they show, so the record stays true. */
    mb_output_stage *stage = r == MB_OK ? mb_output_stage_new("report", "report.json", fl.force, MB_CLI_FORCE_HINT) : NULL;
    mb_preview_sheet *sheet = r == MB_OK ? malloc(sizeof *sheet) : NULL;
    char sheet_staged[PATH_MAX];
    const char *page_staged = NULL;
    if (r == MB_OK && (!sheet || !stage))
        r = mb_error_set(&err, MB_ERR_NOMEM, "out of memory");
    if (r == MB_OK) {
        mb_preview_folder_options po = {0};
        po.tile = (int)fl.tile;
        po.low = fl.low;
        po.force = fl.force;
        po.warning = mb_cli_load_warning;
        po.warning_user = (void *)cmd;
        po.low_option = "--low";
        po.force_hint = MB_CLI_FORCE_HINT;
        po.stage = stage;
        po.staged_path = sheet_staged;
        r = mb_preview_folder(dir, &po, sheet_path, sheet, &err);
    }
    if (r == MB_OK)
        r = mb_output_stage_add(stage, out, replace, &page_staged, &err);
    if (r == MB_OK)
        r = mb_report_html_write(dir, page_staged, sheet_staged, sheet, &err);
    if (r == MB_OK)
        r = mb_output_stage_commit(stage, &err);
    mb_output_stage_free(stage);
    if (r == MB_OK) {
        struct stat page;
        printf("%s: %lld bytes\n", out, stat(out, &page) == 0 ? (long long)page.st_size : 0LL);
    }
    if (sheet)
        mb_preview_sheet_free(sheet);
    free(sheet);
    return r == MB_OK ? 0 : mb_cli_fail(cmd, r, &err);
}
