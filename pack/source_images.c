/* source_images.c - the images channel sources read: headers checked first (so a bad file is
 * reported before any work), then each file decoded once, only the channels used, reduced to
 * one plane per (path, channel) and clamped to [0, 1]. */
#define _POSIX_C_SOURCE 200809L
#include "maskbake.h"

#include "pack/image_oiio.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* Rec.709 / sRGB primaries luminance weights. */
#define MB_LUMA_R 0.2126f
#define MB_LUMA_G 0.7152f
#define MB_LUMA_B 0.0722f

void mb_source_images_free(mb_source_image_set *set)
{
    if (!set)
        return;
    for (int i = 0; i < set->plane_count; ++i) {
        free(set->planes[i].path);
        free(set->planes[i].plane);
    }
    for (int i = 0; i < set->file_count; ++i)
        free(set->files[i].path);
    free(set->planes);
    free(set->files);
    memset(set, 0, sizeof *set);
}

/* The file's index in the set, its header read when new; -1 on error (err set). */
static int open_file(mb_source_image_set *set, const char *path, mb_result *r, mb_error *err)
{
    for (int f = 0; f < set->file_count; ++f)
        if (!strcmp(set->files[f].path, path))
            return f;
    struct stat st;
    if (stat(path, &st) != 0) {
        *r = mb_error_set(err, MB_ERR_INPUT, "%s: cannot read image: %s", path, strerror(errno));
        return -1;
    }
    mb_source_file file;
    memset(&file, 0, sizeof file);
    if ((*r = mb_image_info(path, &file.width, &file.height, &file.channels, &file.bits, err)) != MB_OK)
        return -1;
    mb_source_file *grown = realloc(set->files, (size_t)(set->file_count + 1) * sizeof *grown);
    if (!grown || !(file.path = strdup(path))) {
        if (grown)
            set->files = grown;
        *r = mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory", path);
        return -1;
    }
    set->files = grown;
    set->files[set->file_count] = file;
    return set->file_count++;
}

static mb_result add_plane(mb_source_image_set *set, const mb_source_image *im, mb_error *err)
{
    for (int i = 0; i < set->plane_count; ++i)
        if (set->planes[i].channel == im->channel && !strcmp(set->planes[i].path, im->path))
            return MB_OK;
    mb_result r = MB_OK;
    int f = open_file(set, im->path, &r, err);
    if (f < 0)
        return r;
    const mb_source_file *file = &set->files[f];
    if (im->channel >= file->channels)
        return mb_error_set(err, MB_ERR_INPUT, "%s: has %d channel%s; channel %c was asked for", file->path,
                            file->channels, file->channels == 1 ? "" : "s", "rgba"[im->channel]);
    mb_source_plane *grown = realloc(set->planes, (size_t)(set->plane_count + 1) * sizeof *grown);
    if (!grown)
        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory", im->path);
    set->planes = grown;
    mb_source_plane *p = &set->planes[set->plane_count];
    memset(p, 0, sizeof *p);
    if (!(p->path = strdup(im->path)))
        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory", im->path);
    p->channel = im->channel;
    p->file = f;
    ++set->plane_count;
    return MB_OK;
}

mb_result mb_source_images_open(mb_source_image_set *set, const mb_source_expr *const *exprs,
                                int expr_count, const mb_source_image_options *opts, mb_error *err)
{
    static const mb_source_image_options defaults;
    if (!opts)
        opts = &defaults;
    memset(set, 0, sizeof *set);
    if ((opts->width > 0) != (opts->height > 0) || opts->width < 0 || opts->height < 0)
        return mb_error_set(err, MB_ERR_USAGE, "invalid image size %d x %d", opts->width, opts->height);
    mb_result r = MB_OK;
    for (int e = 0; e < expr_count && r == MB_OK; ++e)
        for (int i = 0; exprs[e] && i < exprs[e]->image_count && r == MB_OK; ++i)
            r = add_plane(set, &exprs[e]->images[i], err);
    if (r != MB_OK) {
        mb_source_images_free(set);
        return r;
    }
    set->width = opts->width;
    set->height = opts->height;
    const char *size_from = "the requested size";
    if (set->width == 0 && set->file_count > 0) {
        set->width = set->files[0].width;
        set->height = set->files[0].height;
        size_from = set->files[0].path;
    }
    /* Mixed integer depths usually mean a source was exported wrongly (an 8-bit mask next to
     * 16-bit ones): refused unless the caller resamples anyway. Float sources (EXR) carry no
     * quantisation and combine with any depth. */
    const mb_source_file *depth_from = NULL;
    for (int f = 0; f < set->file_count && !opts->resize && r == MB_OK; ++f) {
        const mb_source_file *file = &set->files[f];
        if (file->width != set->width || file->height != set->height)
            r = mb_error_set(err, MB_ERR_INPUT, "%s: is %d x %d but %s is %d x %d (sizes must match, or resize)",
                             file->path, file->width, file->height, size_from, set->width, set->height);
        else if (file->bits && depth_from && file->bits != depth_from->bits)
            r = mb_error_set(err, MB_ERR_INPUT,
                             "%s: has %d-bit channels but %s has %d-bit (depths must match, or resize)",
                             file->path, file->bits, depth_from->path, depth_from->bits);
        else if (file->bits && !depth_from)
            depth_from = file;
    }
    if (r != MB_OK)
        mb_source_images_free(set);
    return r;
}

/* Reduces an interleaved image holding channels [chbase, ...) to the plane one source reads. */
static void extract_plane(const mb_image *im, int chbase, int channel, float *plane)
{
    const size_t n = (size_t)im->width * (size_t)im->height;
    const int nc = im->channels;
    for (size_t i = 0; i < n; ++i) {
        float v;
        if (channel >= 0) {
            v = im->pixels[i * (size_t)nc + (size_t)(channel - chbase)];
        } else {
            const float *p = im->pixels + i * (size_t)nc + (size_t)(0 - chbase);
            v = (p[0] == p[1] && p[1] == p[2]) ? p[0] : MB_LUMA_R * p[0] + MB_LUMA_G * p[1] + MB_LUMA_B * p[2];
        }
        plane[i] = v > 0.0f ? (v < 1.0f ? v : 1.0f) : 0.0f; /* NaN -> 0 */
    }
}

/* The channel a plane reads from its file: automatic means luminance (-1) of a colour image,
 * else channel 0. */
static int effective_channel(const mb_source_plane *p, const mb_source_file *f)
{
    return p->channel >= 0 ? p->channel : f->channels >= 3 ? -1 : 0;
}

mb_result mb_source_images_decode(mb_source_image_set *set, mb_error *err)
{
    const size_t texels = (size_t)set->width * (size_t)set->height;
    for (int f = 0; f < set->file_count; ++f) {
        const mb_source_file *file = &set->files[f];
        int lo = 4, hi = 0;
        for (int i = 0; i < set->plane_count; ++i) {
            if (set->planes[i].file != f || set->planes[i].plane)
                continue;
            int ch = effective_channel(&set->planes[i], file);
            int clo = ch < 0 ? 0 : ch, chi = ch < 0 ? 3 : ch + 1;
            lo = clo < lo ? clo : lo;
            hi = chi > hi ? chi : hi;
        }
        if (lo >= hi)
            continue;
        mb_image im = {0};
        mb_result r = mb_image_read_channels(file->path, lo, hi, &im, err);
        if (r != MB_OK)
            return r;
        if (im.width != set->width || im.height != set->height) {
            mb_image resized = {0};
            r = mb_image_resize(&im, set->width, set->height, &resized, err);
            mb_image_free(&im);
            if (r != MB_OK) {
                if (err) {
                    char why[sizeof err->message];
                    memcpy(why, err->message, sizeof why);
                    mb_error_set(err, r, "%s: %s", file->path, why);
                }
                return r;
            }
            im = resized;
            ++set->files_resized;
        }
        for (int i = 0; i < set->plane_count && r == MB_OK; ++i) {
            mb_source_plane *p = &set->planes[i];
            if (p->file != f || p->plane)
                continue;
            if (!(p->plane = malloc(texels * sizeof(float))))
                r = mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for a %d x %d plane", file->path,
                                 set->width, set->height);
            else
                extract_plane(&im, lo, effective_channel(p, file), p->plane);
        }
        mb_image_free(&im);
        if (r != MB_OK)
            return r;
    }
    return MB_OK;
}
