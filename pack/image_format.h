/* image_format.h - the image code that needs no OpenImageIO, linked into both the library and
 * the OpenImageIO module (pack/image_oiio.cpp): the output-format rules of pack/image_oiio.h,
 * so that an output name is checked without loading the module, and mb_image_free. */
#ifndef MB_PACK_IMAGE_FORMAT_H
#define MB_PACK_IMAGE_FORMAT_H

#include "maskbake.h"

#ifdef __cplusplus
extern "C" {
#endif

/* How a pixel is stored in the file. */
typedef enum mb_stored_type {
    MB_STORED_U8 = 0,
    MB_STORED_U16,
    MB_STORED_HALF,
    MB_STORED_FLOAT
} mb_stored_type;

typedef struct mb_file_format {
    const char *plugin;  /* OpenImageIO's writer name: the temporary file's extension is unusable */
    mb_stored_type type;
} mb_file_format;

/* The writer and stored type for path's extension and the requested format (the table of
 * pack/image_oiio.h); MB_ERR_USAGE naming path when the extension cannot hold that format or
 * is unknown. out is untouched on failure. */
mb_result mb_image_resolve_format(const char *path, mb_pixel_format format, mb_file_format *out,
                                  mb_error *err);

#ifdef __cplusplus
}
#endif

#endif
