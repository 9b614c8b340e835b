/* maskbake/image.h - image files beyond maskbake.h's mb_image_read / mb_image_write: headers,
 * channel names, named multi-channel writes and comparisons, through the OpenImageIO module
 * (libmaskbake-oiio.so, loaded on the first call that needs it; see maskbake.h). When it cannot
 * be loaded, every function here returns MB_ERR_FAILED with a one-line message naming the paths
 * tried (mb_image_is_preview_sheet returns 0). mb_image_check_format never loads it.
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
#ifndef MASKBAKE_IMAGE_H
#define MASKBAKE_IMAGE_H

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

/* 1 when path is a preview sheet maskbake drew (mb_preview_write, maskbake/preview.h: its
 * ImageDescription says so), else 0 (missing, unreadable, or any other image). */
int mb_image_is_preview_sheet(const char *path);

#ifdef __cplusplus
}
#endif

#endif /* MASKBAKE_IMAGE_H */
