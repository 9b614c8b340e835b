/* dilate.h - padding: grow baked texels into the gutter so mip levels do not bleed (internal). */
#ifndef MB_BAKE_DILATE_H
#define MB_BAKE_DILATE_H

#include "maskbake.h"

/* Fills, in each of the planes, the texels whose valid[] is 0 and that lie within `radius`
 * texels (8-connected steps) of a valid texel: each pass gives every invalid texel next to valid
 * ones the mean of its valid 8-neighbours, then counts it valid. radius MB_PADDING_INFINITE
 * fills every texel by push-pull (a pyramid of means of valid texels, pulled back down with
 * bilinear blends; plain C in dilate.c); MB_PADDING_NONE does nothing.
 * valid is not modified. Deterministic and independent of thread count. */
mb_result mb_dilate(float *const *planes, int plane_count, const uint8_t *valid, int width,
                    int height, int radius, mb_error *err);

#endif
