/* image_module.h - the boundary between the library and the OpenImageIO module
 * (libmaskbake-oiio.so, built from pack/image_oiio.cpp, the only code that links OpenImageIO).
 * The module exports one symbol, MB_OIIO_MODULE_ENTRY, returning this table of the functions it
 * implements; pack/image_module.c loads the module on first use and forwards every call of
 * pack/image_oiio.h and of maskbake.h's image I/O through it.
 *
 * Bump MB_OIIO_MODULE_ABI whenever the table, a function's signature or a type it passes
 * (mb_image, mb_error, mb_image_write_options, ...) changes: a module from another build is then
 * refused with a message instead of being called with the wrong layout. */
#ifndef MB_PACK_IMAGE_MODULE_H
#define MB_PACK_IMAGE_MODULE_H

#include "maskbake.h"
#include "pack/image_oiio.h"

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define MB_OIIO_MODULE_ABI 5u
#define MB_OIIO_MODULE_ENTRY "mb_oiio_module_table"
#define MB_OIIO_MODULE_FILE "libmaskbake-oiio.so"
/* Names the file to load instead of searching for it (pack/image_module.c says where). */
#define MB_OIIO_MODULE_ENV "MASKBAKE_OIIO_MODULE"

/* The module file the first image call would load ($MASKBAKE_OIIO_MODULE, else the first of
 * the places pack/image_module.c searches that exists) into path, without loading it: the
 * bake's identity hashes it as part of the build. Returns 0 when there is none or it does not
 * fit. */
int mb_image_module_file(char *path, size_t size);

typedef struct mb_oiio_table {
    uint32_t abi_version;  /* MB_OIIO_MODULE_ABI of the module's build */
    uint32_t size;         /* sizeof(mb_oiio_table) of the module's build */
    mb_result (*image_write_rows)(const char *path, int width, int height, int channels,
                                  mb_row_fn rows, void *user, const mb_image_write_options *opts,
                                  mb_error *err);
    mb_result (*image_write_named_rows)(const char *path, int width, int height, int channels,
                                        const char *const *names, mb_row_fn rows, void *user,
                                        const mb_image_write_options *opts, mb_error *err);
    mb_result (*image_write)(const char *path, const mb_image *image,
                             const mb_image_write_options *opts, mb_error *err);
    mb_result (*image_read)(const char *path, mb_image *out, mb_error *err);
    mb_result (*image_read_channels)(const char *path, int chbegin, int chend, mb_image *out,
                                     mb_error *err);
    mb_result (*image_info)(const char *path, int *width, int *height, int *channels, int *bits,
                            mb_error *err);
    mb_result (*image_channel_names)(const char *path, char (*names)[64], int max, int *count,
                                     mb_error *err);
    mb_result (*image_resize)(const mb_image *src, int width, int height, mb_image *dst,
                              mb_error *err);
    mb_result (*image_resample)(const mb_image *src, int width, int height, mb_resample filter,
                                mb_image *dst, mb_error *err);
    mb_result (*image_read_fit)(const char *path, int width, int height, mb_resample filter,
                                mb_image *out, mb_error *err);
    mb_result (*image_compare)(const mb_image *a, const mb_image *b, mb_image_channel_diff *diff,
                               mb_image *absdiff, mb_error *err);
    int (*image_is_preview_sheet)(const char *path);
    mb_result (*canvas_create)(mb_image *canvas, int width, int height, const float rgb[3],
                               mb_error *err);
    mb_result (*canvas_paste)(mb_image *canvas, int x, int y, const mb_image *src, int channel,
                              float gain, mb_error *err);
    mb_result (*canvas_heat)(mb_image *canvas, int x, int y, const mb_image *src, float value_max,
                             const char *map, mb_error *err);
    mb_result (*canvas_mark)(mb_image *canvas, int x, int y, const mb_image *mask,
                             const float rgb[3], mb_error *err);
    mb_result (*canvas_lines)(mb_image *canvas, int x, int y, int width, int height,
                              const float *segments, size_t segment_count, const float rgba[4],
                              mb_error *err);
    mb_result (*canvas_text)(mb_image *canvas, int x, int baseline, int size, const char *text,
                             const float rgb[3], int clip_x, int clip_y, int clip_w, int clip_h,
                             mb_error *err);
    mb_result (*canvas_write)(const char *path, const mb_image *canvas, mb_error *err);
    mb_result (*texture_system_create)(const mb_mesh *mesh, mb_texture_system **out, mb_error *err);
    void (*texture_system_free)(mb_texture_system *ts);
    int (*texture_lookup)(const mb_texture_system *ts, const mb_texture_ref *ref, float s, float t, float dsdx,
                          float dtdx, float dsdy, float dtdy, int n, float *out);
    int (*texture_system_image_size)(const mb_texture_system *ts, int file, int *width, int *height, int *channels);
} mb_oiio_table;

/* The module's one exported function (named MB_OIIO_MODULE_ENTRY): its table, static, never
 * NULL. */
typedef const mb_oiio_table *(*mb_oiio_entry_fn)(void);
const mb_oiio_table *mb_oiio_module_table(void);

#ifdef __cplusplus
}
#endif

#endif
