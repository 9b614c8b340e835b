/* The output-format rules and mb_image_free: image code without OpenImageIO, so the library
 * checks output names without loading the module, and the module writes by the same rules. */
#include "pack/image_format.h"
#include "pack/image_oiio.h"

#include <ctype.h>
#include <stdlib.h>
#include <string.h>

/* Case-insensitive: path ends in ext (lower case, with its dot) after at least one character of
 * a file name. */
static int has_ext(const char *path, const char *ext)
{
    size_t n = strlen(path), e = strlen(ext);
    if (n <= e)
        return 0;
    for (size_t i = 0; i < e; ++i)
        if (tolower((unsigned char)path[n - e + i]) != ext[i])
            return 0;
    return path[n - e - 1] != '/';
}

mb_result mb_image_resolve_format(const char *path, mb_pixel_format f, mb_file_format *out,
                                  mb_error *err)
{
    static const char *const fmt_names[] = {"default", "u8", "u16", "half", "float"};
    const char *fname = (unsigned)f <= MB_FORMAT_FLOAT ? fmt_names[f] : "unknown";
    mb_file_format ff;
    if (!path || !*path)
        return mb_error_set(err, MB_ERR_USAGE, "empty output path");
    if (has_ext(path, ".png") || has_ext(path, ".tga")) {
        const int png = has_ext(path, ".png");
        if (f == MB_FORMAT_DEFAULT || f == MB_FORMAT_U8)
            ff = (mb_file_format){png ? "png" : "targa", MB_STORED_U8};
        else if (png && f == MB_FORMAT_U16)
            ff = (mb_file_format){"png", MB_STORED_U16};
        else
            return mb_error_set(err, MB_ERR_USAGE, "%s: %s cannot hold %s pixels (%s)", path,
                                png ? "PNG" : "TGA", fname,
                                png ? "use u8 or u16, or .exr for half/float"
                                    : "TGA is 8-bit only; use .png, .tif or .exr");
    } else if (has_ext(path, ".tif") || has_ext(path, ".tiff")) {
        if (f == MB_FORMAT_DEFAULT || f == MB_FORMAT_U8)
            ff = (mb_file_format){"tiff", MB_STORED_U8};
        else if (f == MB_FORMAT_U16)
            ff = (mb_file_format){"tiff", MB_STORED_U16};
        else if (f == MB_FORMAT_FLOAT)
            ff = (mb_file_format){"tiff", MB_STORED_FLOAT};
        else
            return mb_error_set(err, MB_ERR_USAGE,
                                "%s: half-float TIFF is poorly supported by importers; use float or .exr",
                                path);
    } else if (has_ext(path, ".exr")) {
        if (f == MB_FORMAT_DEFAULT || f == MB_FORMAT_HALF)
            ff = (mb_file_format){"openexr", MB_STORED_HALF};
        else if (f == MB_FORMAT_FLOAT)
            ff = (mb_file_format){"openexr", MB_STORED_FLOAT};
        else
            return mb_error_set(err, MB_ERR_USAGE, "%s: EXR holds half or float pixels, not %s",
                                path, fname);
    } else {
        return mb_error_set(err, MB_ERR_USAGE,
                            "%s: unsupported image extension (use .png, .exr, .tif, .tiff or .tga)",
                            path);
    }
    *out = ff;
    return MB_OK;
}

mb_result mb_image_check_format(const char *path, mb_pixel_format format, mb_error *err)
{
    mb_file_format ff;
    return mb_image_resolve_format(path, format, &ff, err);
}

void mb_image_free(mb_image *image)
{
    if (!image)
        return;
    free(image->pixels);
    *image = (mb_image){0};
}
