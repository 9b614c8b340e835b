/* layout.h - internal side of pack/layout.c: packing planes into a multi-channel image (custom
 * layouts, the public side: maskbake/layout.h).
 *
 * Everything that interleaves channels into rows goes through one place, mb_slots_compose_row:
 * the built-in layouts (mb_layout_write), custom layouts parsed from text (job files) and
 * `maskbake pack` (pack/pack.c) all reduce to "up to four slots, each a plane or a constant,
 * with a transform".
 */
#ifndef MB_PACK_LAYOUT_H
#define MB_PACK_LAYOUT_H

#include "maskbake/layout.h"

/* One output channel: plane[y * width + x] or, where plane is NULL, constant; then transform. */
typedef struct mb_slot {
    const float *plane;
    float constant;
    mb_transform transform;
} mb_slot;

/* An image described by its slots (the planes are borrowed, not owned). */
typedef struct mb_slot_image {
    int width, height;
    int count;          /* 1..4 output channels */
    mb_slot slots[4];
} mb_slot_image;

/* Fills row y (width * count floats). */
void mb_slots_compose_row(const mb_slot_image *image, int y, float *row);

/* Writes the slots to path row by row through mb_image_write_rows (no full-size buffer). */
mb_result mb_slots_write(const char *path, const mb_slot_image *image,
                         const mb_image_write_options *opts, mb_error *err);

/* Binds a custom layout to a channel set: the slots read the set's planes or constants. */
void mb_custom_layout_bind(const mb_custom_layout *layout, const mb_channel_set *set,
                           mb_slot_image *out);

#endif
