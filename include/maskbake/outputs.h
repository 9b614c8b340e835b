/* maskbake/outputs.h - the one place where channel sources meet layouts (pack/outputs.c): which source
 * fills each slot of each packed image a bake writes, which signals that needs, and the
 * evaluation and writing of those images. `maskbake bake` (CLI flags and job files) and
 * `maskbake plan` both go through it.
 *
 * Rules:
 * - Every layout channel has one source for the whole bake (mb_channel_sources). The defaults
 *   are the specification's 0.5 for metallic, detail mask, smoothness, desaturated albedo and
 *   detail smoothness, the baked "ao" for AO, and the baked normal.x, normal.y, normal.z for the
 *   normal channels.
 * - An output is a layout (built-in or custom, mb_layout_parse) plus, per slot, an optional
 *   override source. A slot without one reads its layout channel's source through the layout's
 *   transform (gltf-orm's G is 1 - smoothness), so every map that shows a channel shows the same
 *   values: the ORM map's R is the mask map's G, bit for bit.
 * - An override is what the slot holds, as in `maskbake pack` (no transform applied).
 * - Each distinct source is evaluated once per bake, however many outputs read it.
 * - An output of another size than the bake is composed at the bake's size and resampled with
 *   OIIO's resize (values clamped back to [0, 1]).
 * - A built-in map of signals (bent-normal, height, ...) is a layout of placeholders whose slots
 *   are all overrides, so it is an output like any other: its slots can be given other sources.
 */
#ifndef MASKBAKE_OUTPUTS_H
#define MASKBAKE_OUTPUTS_H

#include "maskbake.h"
#include "maskbake/layout.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mb_channel_sources {
    mb_source_expr source[MB_CH_COUNT];
    int given[MB_CH_COUNT];     /* nonzero: set by the user rather than the default */
} mb_channel_sources;

/* Fills every channel with its default source (see above); given[] all zero. */
mb_result mb_channel_sources_init(mb_channel_sources *s, mb_error *err);

/* Replaces channel ch's source with *e (ownership moves; *e is zeroed) and marks it given. */
void mb_channel_sources_set(mb_channel_sources *s, mb_channel ch, mb_source_expr *e);

void mb_channel_sources_free(mb_channel_sources *s);

typedef struct mb_output {
    char *path;                 /* the file written */
    char *name;                 /* how messages and the glTF name it (the file name) */
    mb_custom_layout layout;
    mb_source_expr overrides[4];/* node_count 0: the layout slot's own channel or constant */
    mb_image_write_options write;
    int no_dither;              /* nonzero: never dithered, whatever the bake's setting (ID colours) */
    int width, height;          /* 0: the bake's size */
} mb_output;

/* The built-in outputs of `--outputs`: "mask" (hdrp-mask, mask.png), "orm" (gltf-orm, orm.png),
 * "normal" (normal, normal.png), "detail" (hdrp-detail, detail.png); the layout names
 * hdrp-mask, gltf-orm and hdrp-detail name the same. And maps of their own signals, each slot a
 * signal: "bent-normal" (bent_normal.png, RGB = bent-normal.x|y|z), "thickness" (thickness.png),
 * "height" (height.png, 16-bit), "object-normal" (object_normal.png), "position" (position.png,
 * 16-bit), "id" (id.png, 8-bit, not dithered). Fills the layout (a signal map's slots are
 * placeholders its overrides fill: mb_output_builtin_init) and the default file name into
 * *file_name; returns 0 for an unknown name. */
int mb_output_builtin(const char *name, mb_custom_layout *layout, const char **file_name);

/* A built-in output as o's layout, slot overrides (replacing any), write format and dither;
 * o's path and name are left. MB_ERR_USAGE for an unknown name. */
mb_result mb_output_builtin_init(const char *name, mb_output *o, mb_error *err);

/* An output set: several built-in outputs under file names of their own. */
typedef struct mb_output_group_entry {
    const char *output;         /* a built-in output name */
    const char *file;
} mb_output_group_entry;

/* The entries of set `name` ("hdrp-lit": MaskMap.png, NormalMap.png, BentNormalMap.png,
 * HeightMap.png, ThicknessMap.png, DetailMap.png, named after HDRP Lit's texture properties)
 * and *count, or NULL and 0. */
const mb_output_group_entry *mb_output_group(const char *name, int *count);

/* The names mb_output_builtin knows and the set names, NULL-terminated (for hints). */
const char *const *mb_output_builtin_names(void);

/* Whether slot c's source is the smoothness channel as stored (so "normal-variance" in an
 * override there means the filtered smoothness). */
int mb_output_slot_is_smoothness(const mb_custom_layout *layout, int c);

/* Slot c of an output: the source it reads and the transform applied, or NULL with *constant
 * set when the slot is a constant of a custom layout. */
const mb_source_expr *mb_output_slot_source(const mb_output *o, int c, const mb_channel_sources *s,
                                            mb_transform *transform, float *constant);

/* MB_SIGNAL_BIT set of every signal the outputs read. */
mb_signal_set mb_outputs_signals(const mb_output *outputs, int count, const mb_channel_sources *s);

/* The distinct sources the outputs read, in first-use order, into list (capacity cap); returns
 * how many there are (may exceed cap: then only cap were stored). */
int mb_outputs_sources(const mb_output *outputs, int count, const mb_channel_sources *s,
                       const mb_source_expr **list, int cap);

/* Evaluates every source the outputs read from in (planes cached across outputs), then writes
 * each output atomically, up to in->threads of them at once. On failure err is the first
 * failing output's. MB_ERR_USAGE when an input lacks a signal. */
mb_result mb_outputs_write(const mb_output *outputs, int count, const mb_channel_sources *s,
                           const mb_source_inputs *in, mb_error *err);

void mb_output_free(mb_output *o);

#ifdef __cplusplus
}
#endif

#endif /* MASKBAKE_OUTPUTS_H */
