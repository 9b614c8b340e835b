/* maskbake/layout.h - layouts named by text (job files, --layout, maskbake pack): up to four
 * slots, each a channel of an mb_channel_set (maskbake.h) or a constant. */
#ifndef MASKBAKE_LAYOUT_H
#define MASKBAKE_LAYOUT_H

#include "maskbake.h"

#ifdef __cplusplus
extern "C" {
#endif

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

/* Composes and writes a custom layout (same rules as mb_layout_write). */
mb_result mb_custom_layout_write(const char *path, const mb_custom_layout *layout,
                                 const mb_channel_set *set, const mb_image_write_options *opts,
                                 mb_error *err);

/* The neutral value of a channel (what mb_channel_set_init puts in constants). */
float mb_channel_neutral(mb_channel ch);

/* The channel of that name (mb_channel_name), or MB_CH_COUNT. */
mb_channel mb_channel_from_name(const char *name);

#ifdef __cplusplus
}
#endif

#endif /* MASKBAKE_LAYOUT_H */
