/* image_oiio.h - the library's own image helpers (resampling, the preview sheet's canvas) beside
 * the public ones of maskbake/image.h (which also states the output formats' rules), all
 * implemented in image_oiio.cpp (the one C++ file that includes OpenImageIO headers), which is
 * built as the module libmaskbake-oiio.so and loaded on the first call that needs it
 * (pack/image_module.c says where it is looked for). When it cannot be loaded, every function
 * here returns MB_ERR_FAILED with a one-line message naming the paths tried, and image outputs
 * are left empty. mb_image_check_format and mb_image_free never load it (pack/image_format.c).
 * A new function here or in maskbake/image.h needs an entry in pack/image_module.h's table and
 * a forwarder in pack/image_module.c. Plain C.
 */
#ifndef MB_PACK_IMAGE_OIIO_H
#define MB_PACK_IMAGE_OIIO_H

#include "maskbake/image.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Resamples src to width x height with OIIO's ImageBufAlgo::resize and its default filter
 * (blackman-harris up, lanczos3 down: both can overshoot slightly, so callers that need a
 * range clamp afterwards). dst is allocated; src is unchanged. */
mb_result mb_image_resize(const mb_image *src, int width, int height, mb_image *dst, mb_error *err);

/* ---------------------------------------------------------------- preview sheets (pack/preview.c)
 *
 * A canvas is an mb_image of 4 float channels (RGBA, A = 1 everywhere), drawn on in place with
 * ImageBufAlgo. Positions are canvas pixels (x right, y down); everything drawn is clipped to
 * the canvas. */

/* How a picture is resampled. */
typedef enum mb_resample {
    MB_RESAMPLE_DEFAULT = 0, /* OIIO's choice: blackman-harris enlarging, lanczos3 shrinking */
    MB_RESAMPLE_SHARP,       /* lanczos3 shrinking (legible detail, may overshoot: clamp), box
                                enlarging (each texel a square block); beyond 4:1 a box step to
                                twice the size comes first (the 2D filter's cost) */
    MB_RESAMPLE_BOX          /* the mean of the footprint both ways: no overshoot, so a value
                                above 0 means some source value under the pixel was above 0 */
} mb_resample;

/* mb_image_resize with a chosen filter. */
mb_result mb_image_resample(const mb_image *src, int width, int height, mb_resample filter,
                            mb_image *dst, mb_error *err);

/* Reads path as mb_image_read does (every channel, unassociated alpha, no colour conversion)
 * and resamples it to width x height; the full-size pixels are held in the file's own type
 * (a 4096^2 8-bit RGBA map takes 64 MB, not 256), and only the result is float. */
mb_result mb_image_read_fit(const char *path, int width, int height, mb_resample filter,
                            mb_image *out, mb_error *err);

/* Allocates a width x height canvas filled with the opaque colour rgb. */
mb_result mb_canvas_create(mb_image *canvas, int width, int height, const float rgb[3],
                           mb_error *err);

/* Pastes src at (x, y): channel >= 0 as grey (that channel in R, G and B) times gain; channel
 * -1 as colour (channels 0..2; fewer channels repeat the last). Clamped to [0, 1]. */
mb_result mb_canvas_paste(mb_image *canvas, int x, int y, const mb_image *src, int channel,
                          float gain, mb_error *err);

/* Pastes channel 0 of src at (x, y) through the named OIIO colour map ("inferno", ...), with
 * 0 at the map's start and value_max (> 0) at its end; values beyond are clamped. */
mb_result mb_canvas_heat(mb_image *canvas, int x, int y, const mb_image *src, float value_max,
                         const char *map, mb_error *err);

/* Paints rgb over every pixel at (x, y) + (i, j) where channel 0 of mask at (i, j) is above 0. */
mb_result mb_canvas_mark(mb_image *canvas, int x, int y, const mb_image *mask, const float rgb[3],
                         mb_error *err);

/* Draws segment_count line segments (u0 v0 u1 v1 each, in [0, 1]^2 with v down) mapped onto
 * the rectangle (x, y, width, height): u = 0 is its first column and u = 1 its last. Clipped
 * to the rectangle; one pixel wide (ImageBufAlgo::render_line), blended with opacity rgba[3]. */
mb_result mb_canvas_lines(mb_image *canvas, int x, int y, int width, int height,
                          const float *segments, size_t segment_count, const float rgba[4],
                          mb_error *err);

/* Draws UTF-8 text with its baseline's left end at (x, baseline), size pixels tall, in the
 * DejaVu Sans font (Debian: fonts-dejavu-core), inside the rectangle (clip_x, clip_y, clip_w,
 * clip_h): text wider than it is set smaller to fit (not below 8 px), and cut at its edges.
 * A missing font is MB_ERR_FAILED naming the package. */
mb_result mb_canvas_text(mb_image *canvas, int x, int baseline, int size, const char *text,
                         const float rgb[3], int clip_x, int clip_y, int clip_w, int clip_h,
                         mb_error *err);

/* Writes the canvas's RGB to path (8-bit PNG or any format mb_image_write takes, no dither),
 * atomically, with the ImageDescription that mb_image_is_preview_sheet recognises. */
mb_result mb_canvas_write(const char *path, const mb_image *canvas, mb_error *err);


#ifdef __cplusplus
}
#endif

#endif
