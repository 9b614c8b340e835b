/* maskbake/report.h - a bake folder's reports. report.json (report/report_json.c): what was
 * baked, with which resolved settings, how long each step took and how many rays it cost,
 * written through jansson and assembled section by section (one function each, in a table), so
 * a new pass or stage adds its figures by adding one function.
 *
 * report.html (report/report_html.c): one self-contained page for a bake's output folder that
 * opens offline from a file. It shows report.json's figures (texels, coverage, misses, back-face
 * hits, rays and seconds per pass with the channels that needed each pass, resolved settings),
 * the channel tiles and the whole preview sheet, and a 3D view (three.js, bundled into the
 * binary at build time from web/report.js) of the exported model with the baked maps.
 *
 * Everything the page shows is inside it: the model and its buffers and textures are base64 in a
 * JSON script element, and the sheet is a data: URI, so nothing is fetched when it is viewed
 * (browsers refuse fetches of file:// URLs). Every figure is an element with data-key (its path
 * in report.json, "rays.ao", "passes.1.seconds") and data-value (the JSON value), so a test can
 * check the page against the report.
 */
#ifndef MASKBAKE_REPORT_H
#define MASKBAKE_REPORT_H

#include "maskbake.h"
#include "maskbake/output.h"
#include "maskbake/outputs.h"
#include "maskbake/preview.h"

#ifdef __cplusplus
extern "C" {
#endif

struct json_t; /* jansson's json_t */

/* One texture set of a bake of several (one per material, per UDIM tile or both): its material,
 * tile, counts and files. */
typedef struct mb_report_material {
    size_t index;                   /* in the low poly's materials */
    const char *name;               /* the material's name, or NULL for a set of every material */
    int udim;                       /* its UDIM tile, or 0 */
    const mb_bake_stats *stats;     /* its bake's counts and resolved distances */
    const char *const *outputs;     /* its files, output_count of them */
    int output_count;
} mb_report_material;

/* What report.json states; every pointer is borrowed for the call. */
typedef struct mb_report {
    const mb_bake_stats *stats;     /* resolved options and counts of the bake */
    const mb_bake_options *options; /* as passed to mb_bake (floor) */
    const mb_bake_result *result;   /* the planes (adaptive rays per texel), or NULL */
    const mb_channel_sources *channels; /* every layout channel's source */
    const mb_output *images;        /* the packed images written, image_count of them */
    int image_count;
    double base_smoothness;         /* < 0: not given */
    mb_normal_convention normal_convention;
    double max_miss;
    const char *const *notes;       /* things the user was told on stderr, note_count of them */
    int note_count;
    const char *const *input_warnings; /* the loaders' warnings about the input files, as said on
                                       stderr (mb_load_options.warning) */
    int input_warning_count;
    const char *low, *high, *cage;  /* input paths (cage, high may be NULL) */
    const char *const *outputs;     /* output paths written, output_count of them */
    int output_count;
    const mb_report_material *materials; /* several texture sets: one per set, else NULL; the
                                       counts above are then their sums */
    int material_count;
    int tiles;                      /* nonzero: the sets are UDIM tiles, listed as "tiles" */
    double seconds_load, seconds_write, seconds_total;
    uint64_t peak_rss_bytes;
    const mb_bake_plan *plan;       /* the passes' needed_by, or NULL: passes[].needed_by left out */
    const char *const *id_names;    /* the id map's region names (the high poly's materials), or NULL */
    const struct json_t *groups;    /* bake groups: the "groups" section (a jansson object), or NULL */
    int id_name_count;
} mb_report;

/* Lines said to the user that the report lists (mb_report.input_warnings); zero-initialised is
 * empty, mb_report_lines_free releases it. */
typedef struct mb_report_lines {
    char **items;
    int count;
} mb_report_lines;

/* Appends a copy of line; out of memory, the line is left out of the report (it was said). */
void mb_report_lines_add(mb_report_lines *lines, const char *line);

void mb_report_lines_free(mb_report_lines *lines);

/* "mask.png:G orm.png:R" into text (n bytes): every slot of the outputs whose source reads one
 * of signals; each also appended to list (a jansson array, may be NULL). */
void mb_report_slots_reading(const mb_output *outputs, int output_count, const mb_channel_sources *channels,
                             mb_signal_set signals, char *text, size_t n, struct json_t *list);

/* Writes the report as JSON to path, atomically (temporary name, then rename).
 * MB_ERR_OUTPUT when it cannot be written. */
mb_result mb_report_write(const char *path, const mb_report *report, mb_error *err);

/* Writes out_path (atomically: a temporary name, then rename) from DIR/report.json, the model
 * the report lists (model.gltf with its buffers and images, or model.glb with its external
 * images) and sheet_path, the preview sheet drawn with layout sheet (both may be NULL: no sheet
 * and no channel tiles). MB_ERR_INPUT when the report is missing or not a maskbake report, or a
 * listed file cannot be read (named); MB_ERR_OUTPUT when the page cannot be written. */
mb_result mb_report_html_write(const char *dir, const char *out_path, const char *sheet_path,
                               const mb_preview_sheet *sheet, mb_error *err);

/* Writes page_path, the index.html of the batch summary at summary_path (report/batch_index.c):
 * each job with its status, seconds, compare result and a link to its report.html relative to
 * page_folder, the folder the page is committed to (page_path may be a staged file elsewhere;
 * the caller decides what it may replace). MB_ERR_INPUT when the summary cannot be read,
 * MB_ERR_OUTPUT when the page cannot be written. */
mb_result mb_batch_index_write(const char *summary_path, const char *page_path, const char *page_folder,
                               mb_error *err);

/* 1 when path is a page a maskbake page writer wrote (its generator meta tag, within the first
 * 512 bytes, says so), else 0: such a page may be replaced without force. */
int mb_html_is_maskbake_page(const char *path);

/* ---------------------------------------------------------------- a folder's sheet (report/preview_folder.c) */

#define MB_PREVIEW_FOLDER_MAX_DIFFS 16

/* The sheet of a bake's output folder. Zero means defaults. */
typedef struct mb_preview_folder_options {
    const char *out;              /* the sheet; NULL: DIR/preview.png */
    const char *title_dir;        /* the folder named in the sheet's title; NULL: DIR */
    int tile;                     /* 0: MB_PREVIEW_DEFAULT_TILE */
    const mb_mesh *low_mesh;      /* the low poly whose UV edges are drawn, or NULL ... */
    const char *low;              /* ... this mesh, or NULL: report.json's inputs.low when it exists,
                                     else DIR/model.gltf or .glb, else no wireframe (warned) */
    const char *const *diffs;     /* compare difference images, at most MB_PREVIEW_FOLDER_MAX_DIFFS */
    int diff_count;
    const mb_preview_plane *planes; /* in-memory coverage, misses, heat maps (a bake's result) */
    int plane_count;
    int force;                    /* replace a file at out that is no sheet nor listed output */
    mb_output_stage *stage;       /* when given, the sheet is staged there for out (the caller commits
                                     it, maskbake/output.h); NULL: written at out itself (a bake's
                                     preview, whose out is inside its own staging folder) */
    char *staged_path;            /* with stage, may be NULL: PATH_MAX bytes that get where the sheet
                                     was written */
    void (*warning)(void *user, const char *text); /* a listed image missing, no low poly found;
                                     NULL: not said */
    void *warning_user;
    const char *low_option;       /* how the warning names the setting low ("--low"); NULL: "low" */
    const char *force_hint;       /* how the guard's refusal names force ("use --force"); NULL: "set force" */
} mb_preview_folder_options;

/* Reads DIR/report.json, draws the sheet of the images it lists (found in DIR by name; listed
 * but missing ones are warned about and left out) and writes it (mb_preview_write), never over
 * a file it reads. out_path (PATH_MAX, may be NULL) gets the sheet's path (out, written there or
 * staged for it), sheet (may be NULL) its layout, released with mb_preview_sheet_free (also
 * after a failure). MB_ERR_INPUT when DIR has no maskbake report.json or an image or the mesh
 * cannot be read, MB_ERR_OUTPUT when the sheet cannot be written. */
mb_result mb_preview_folder(const char *dir, const mb_preview_folder_options *opts, char *out_path,
                            mb_preview_sheet *sheet, mb_error *err);

#ifdef __cplusplus
}
#endif

#endif /* MASKBAKE_REPORT_H */
