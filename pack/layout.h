/* layout.h - internal side of pack/layout.c: packing planes into a multi-channel image.
 *
 * Everything that interleaves channels into rows goes through one place, mb_slots_compose_row:
 * the built-in layouts (mb_layout_write), custom layouts parsed from text (job files) and
 * `maskbake pack` (pack/pack.c) all reduce to "up to four slots, each a plane or a constant,
 * with a transform".
 */
#ifndef MB_PACK_LAYOUT_H
#define MB_PACK_LAYOUT_H

#include "maskbake.h"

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

/* A layout named by text: each channel is a channel of a mb_channel_set or a constant. */
typedef struct mb_custom_slot {
    int is_constant;
    float constant;             /* when is_constant, in [0, 1] */
    mb_layout_channel channel;  /* otherwise */
} mb_custom_slot;

typedef struct mb_custom_layout {
    char name[64];              /* the built-in name, or "custom" */
    int channel_count;          /* 1..4 */
    mb_custom_slot slots[4];
} mb_custom_layout;

/* Parses a layout description: a built-in name ("hdrp-mask", "hdrp-detail", "gltf-orm", "normal") or
 * 1 to 4 comma-separated entries, each a channel name (mb_channel_name) optionally followed by
 * ":invert", the alias "roughness" (= "smoothness:invert"), or a constant in [0, 1].
 * Example: "ao,smoothness:invert,metallic,1" is an ORM map with an opaque alpha.
 * Whitespace around entries is ignored. Bad text is MB_ERR_USAGE naming the entry. */
mb_result mb_layout_parse(const char *text, mb_custom_layout *out, mb_error *err);

/* The custom form of a built-in layout (no constants). */
void mb_custom_layout_from(const mb_layout *layout, mb_custom_layout *out);

/* Binds a custom layout to a channel set: the slots read the set's planes or constants. */
void mb_custom_layout_bind(const mb_custom_layout *layout, const mb_channel_set *set,
                           mb_slot_image *out);

/* Composes and writes a custom layout (same rules as mb_layout_write). */
mb_result mb_custom_layout_write(const char *path, const mb_custom_layout *layout,
                                 const mb_channel_set *set, const mb_image_write_options *opts,
                                 mb_error *err);

/* The neutral value of a channel (what mb_channel_set_init puts in constants). */
float mb_channel_neutral(mb_channel ch);

/* The channel of that name (mb_channel_name), or MB_CH_COUNT. */
mb_channel mb_channel_from_name(const char *name);

#endif
