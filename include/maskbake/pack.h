/* maskbake/pack.h - library side of `maskbake pack`: build a packed map (HDRP mask, HDRP detail, glTF
 * ORM) from grayscale images and constants, one source per output channel.
 *
 * Source rules (documented in `maskbake pack --help`):
 * - A source is a channel source expression (the grammar in maskbake.h, pack/source.c) without
 *   signals: a constant in [0, 1] ("0.5", "1"), an image path with optional modifiers ":r",
 *   ":g", ":b", ":a" (take that channel) and ":invert" (1 - v), e.g. "rough.png:invert" or
 *   "packed.tga:g:invert", or a function of those ("remap(height.exr, 0.2, 0.8)",
 *   "mul(cavity.png, 0.5)"). Text that reads as a number is a constant: use "./1" for a file
 *   named 1. A trailing ":word" that is not a modifier stays part of the path.
 * - An image without a channel modifier: 1- or 2-channel images give channel 0; colour (3- or
 *   4-channel) images give their Rec.709 luminance 0.2126 R + 0.7152 G + 0.0722 B, computed on
 *   the values as stored (no sRGB decoding: a mask map is linear data, and the detail map's
 *   desaturated albedo is what HDRP reads back without conversion). Where R = G = B the result
 *   is R exactly, so gray images saved as RGB keep their bits.
 * - A channel without a source takes the specification's default, 0.5.
 * - Every value is clamped to [0, 1] (NaN -> 0): packed channels are fractions.
 * - All images must have the same size (the output's size), else MB_ERR_INPUT naming both
 *   files and sizes, unless resize is set: then each is resampled with OIIO's resize to the
 *   output size (width/height if given, else the first image's size in R, G, B, A order,
 *   where the albedo counts as R and the normal map as G).
 * - hdrp-detail extras: normal_map gives X (its channel 0) -> A and Y (channel 1) -> G, with
 *   normal_y_flip for DirectX-style maps (G' = 1 - G); the map is read as stored, i.e. already
 *   encoded to [0, 1]. albedo gives R (desaturated as above). They conflict with an explicit
 *   source for the same channel (MB_ERR_USAGE).
 * - The output path may not be one of the inputs (same file by device and inode): MB_ERR_USAGE,
 *   and nothing is written. An existing output file is replaced only with overwrite set
 *   (else MB_ERR_OUTPUT); the replacement is atomic (temporary name, then rename).
 */
#ifndef MASKBAKE_PACK_H
#define MASKBAKE_PACK_H

#include "maskbake.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mb_pack_options {
    const char *layout;          /* built-in layout name; NULL -> "hdrp-mask" */
    const char *sources[4];      /* source texts of output channels R, G, B, A, or NULL (0.5);
                                    beyond the layout's count they must be NULL */
    const char *normal_map;      /* hdrp-detail only, or NULL */
    const char *albedo;          /* hdrp-detail only, or NULL */
    int normal_y_flip;
    int resize;                  /* nonzero: resample images of another size */
    int width, height;           /* output size; 0 -> the first image's size */
    int overwrite;               /* nonzero: replace an existing output file (never an input) */
    mb_image_write_options write;
} mb_pack_options;

typedef struct mb_pack_stats {
    int width, height, channels;
    int images_read;             /* distinct image files decoded */
    int images_resized;
} mb_pack_stats;

/* Builds and writes the packed image to out_path (format by extension, as mb_image_write).
 * When every channel is a constant, width and height must be given (MB_ERR_USAGE otherwise).
 * stats may be NULL. */
mb_result mb_pack(const char *out_path, const mb_pack_options *opts, mb_pack_stats *stats,
                  mb_error *err);

#ifdef __cplusplus
}
#endif

#endif /* MASKBAKE_PACK_H */
