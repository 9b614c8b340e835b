/* image_oiio.h - internal image helpers beyond the public API, implemented in image_oiio.cpp
 * (the one C++ file that includes OpenImageIO headers). Plain C; used by pack/pack.c.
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

/* Reads only the header: size and channel count. MB_ERR_INPUT naming path on failure. */
/* bits (may be NULL): bits per channel of an integer format as stored, 0 for half/float. */
mb_result mb_image_info(const char *path, int *width, int *height, int *channels, int *bits,
                        mb_error *err);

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

#ifdef __cplusplus
}
#endif

#endif
