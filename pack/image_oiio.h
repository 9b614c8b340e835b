/* image_oiio.h - internal image helpers beyond the public API, implemented in image_oiio.cpp
 * (the one C++ file that includes OpenImageIO headers), which is built as the module
 * libmaskbake-oiio.so and loaded on the first call that needs it (pack/image_module.c says
 * where it is looked for). When it cannot be loaded, every function here returns MB_ERR_FAILED
 * with a one-line message naming the paths tried (mb_image_is_preview_sheet returns 0), and
 * image outputs are left empty. mb_image_check_format and mb_image_free never load it
 * (pack/image_format.c). A new function here needs an entry in pack/image_module.h's table and
 * a forwarder in pack/image_module.c. Plain C.
 *
 * Output formats by extension (anything else is MB_ERR_USAGE):
 *   .png        U8 (default), U16
 *   .tga        U8 only (the format has no deeper integer or float depth)
 *   .tif/.tiff  U8 (default), U16, FLOAT
 *   .exr        HALF (default), FLOAT; zip compression
 * A depth the format cannot hold is MB_ERR_USAGE (it is a wrong option, not a broken disk).
 * Integer formats clamp to [0, 1] (NaN -> 0). Files carry no colour-space metadata (no sRGB,
 * gAMA or iCCP chunk in PNG): the data are linear and importers must not convert them.
 * 8-bit output is dithered on every channel, the fourth included (the mask map's A is
 * smoothness, not coverage): a uniform +-1/2-step offset from a hash of (x, y, channel,
 * opts->dither_seed) before rounding, so the mean is exact and a value moves at most one step;
 * values within 1/1000 of a step of a code (8-bit sources, 0, 1) are kept exactly.
 * Write errors are detected at the file level too (short writes, flush, close).
 */
#ifndef MB_PACK_IMAGE_OIIO_H
#define MB_PACK_IMAGE_OIIO_H

#include "maskbake.h"

#ifdef __cplusplus
extern "C" {
#endif

/* MB_OK when path's extension can hold format (the rules above), else the writer's
 * MB_ERR_USAGE message; so a bad output is refused before any work. */
mb_result mb_image_check_format(const char *path, mb_pixel_format format, mb_error *err);

/* Loads the OpenImageIO module now rather than on the first image call, so that a command that
 * will read or write images fails before its work when the module is missing. MB_ERR_FAILED
 * with the message above. Thread-safe. State, once per process: a loaded module stays loaded;
 * a failed load is not kept, so this call (or any image call) after a failure tries again. */
mb_result mb_image_module_load(mb_error *err);

/* Starts loading the module on a thread of its own and returns at once, so the load overlaps
 * work that needs no image (reading the meshes). mb_image_module_load waits for it and reports
 * its result. Starts nothing when the module is loaded or a load is running (and when the
 * thread cannot be made, the first image call loads the module). */
void mb_image_module_load_start(void);

/* Waits for a load mb_image_module_load_start began, if one runs; loads nothing itself. Call
 * it before the process exits, so no load is left running. */
void mb_image_module_load_wait(void);

/* Reads only the header: size and channel count. MB_ERR_INPUT naming path on failure. */
/* bits (may be NULL): bits per channel of an integer format as stored, 0 for half/float. */
mb_result mb_image_info(const char *path, int *width, int *height, int *channels, int *bits,
                        mb_error *err);

/* mb_image_write_rows with one name per channel (EXR keeps them) and any channel count: the
 * multi-channel images of named planes (the parts of sharded bakes). */
mb_result mb_image_write_named_rows(const char *path, int width, int height, int channels,
                                    const char *const *names, mb_row_fn rows, void *user,
                                    const mb_image_write_options *opts, mb_error *err);

/* The names of path's channels in the order mb_image_read returns them: names[i] for i below
 * *count (at most max; longer names are truncated to 63 bytes). MB_ERR_INPUT naming path. */
mb_result mb_image_channel_names(const char *path, char (*names)[64], int max, int *count, mb_error *err);

/* Reads channels [chbegin, chend) of path into out (out->channels = chend - chbegin), with the
 * same rules as mb_image_read (unassociated alpha, no colour conversion). chend -1 = all. */
mb_result mb_image_read_channels(const char *path, int chbegin, int chend, mb_image *out,
                                 mb_error *err);

/* Resamples src to width x height with OIIO's ImageBufAlgo::resize and its default filter
 * (blackman-harris up, lanczos3 down: both can overshoot slightly, so callers that need a
 * range clamp afterwards). dst is allocated; src is unchanged. */
mb_result mb_image_resize(const mb_image *src, int width, int height, mb_image *dst, mb_error *err);

/* How one channel of two same-size images differs, in the files' normalised units (8-bit code
 * / 255, 16-bit / 65535, float as stored). */
typedef struct mb_image_channel_diff {
    double rmse;       /* sqrt(mean((a - b)^2)) */
    double max_abs;    /* largest |a - b|, first found at (max_x, max_y) */
    double mean_abs;   /* mean |a - b| */
    double bias;       /* mean(a) - mean(b): a systematic shift that RMSE hides under noise */
    double psnr;       /* 20 log10(1 / rmse) in dB, peak 1; INFINITY when rmse is 0 */
    int max_x, max_y;
} mb_image_channel_diff;

/* Compares a and b channel by channel with ImageBufAlgo::compare and computePixelStats, on one
 * thread (so the figures do not depend on the machine). diff holds a->channels entries. Sizes
 * or channel counts that differ are MB_ERR_INPUT. absdiff (may be NULL) receives |a - b|
 * (ImageBufAlgo::absdiff), allocated. Non-finite values follow compare's rule: NaN matches
 * NaN and Inf matches Inf (of either sign); any other pairing with a non-finite value makes
 * that channel's max_abs, mean_abs and rmse infinite (and its absdiff texel Inf). */
mb_result mb_image_compare(const mb_image *a, const mb_image *b, mb_image_channel_diff *diff,
                           mb_image *absdiff, mb_error *err);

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

/* 1 when path is an image that mb_canvas_write wrote (its ImageDescription says so), else 0
 * (missing, unreadable, or any other image). */
int mb_image_is_preview_sheet(const char *path);

#ifdef __cplusplus
}
#endif

#endif
