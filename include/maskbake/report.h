/* maskbake/report.h - report.html: one self-contained page for a bake's output folder that opens
 * offline from a file. It shows report.json's figures (texels, coverage, misses, back-face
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
#include "maskbake/preview.h"

#ifdef __cplusplus
extern "C" {
#endif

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

#ifdef __cplusplus
}
#endif

#endif /* MASKBAKE_REPORT_H */
