/* pack.c - packs images and constants into one multi-channel map (the rules are in pack.h).
 * Images are decoded once per file (only the channels used), reduced to one plane per output
 * channel, and written row by row through pack/layout.c's slot writer. */
#define _POSIX_C_SOURCE 200809L
#include "pack/pack.h"

#include "pack/image_oiio.h"
#include "pack/layout.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* Rec.709 / sRGB primaries luminance weights. */
#define MB_LUMA_R 0.2126f
#define MB_LUMA_G 0.7152f
#define MB_LUMA_B 0.0722f

static const char *const slot_names[4] = {"R", "G", "B", "A"};

static int parse_unit_number(const char *text, float *out)
{
    char *end = NULL;
    errno = 0;
    double v = strtod(text, &end);
    if (end == text || *end || errno)
        return 0;  /* not a number at all */
    *out = (float)v;
    return isfinite(v) && v >= 0.0 && v <= 1.0 ? 1 : -1;
}

/* The modifier a ":word" suffix names: 0..3 a channel, 4 invert, -1 none. */
static int modifier_of(const char *word)
{
    static const char *const words[] = {"r", "g", "b", "a", "invert"};
    for (int i = 0; i < 5; ++i)
        if (!strcmp(word, words[i]))
            return i;
    return -1;
}

mb_result mb_pack_source_parse(const char *text, mb_pack_source *out, mb_error *err)
{
    memset(out, 0, sizeof *out);
    out->channel = -1;
    if (!text || !*text)
        return mb_error_set(err, MB_ERR_USAGE, "empty source (give an image path or a constant in [0, 1])");
    float v;
    int num = parse_unit_number(text, &v);
    if (num == 1) {
        out->is_set = out->is_constant = 1;
        out->constant = v;
        return MB_OK;
    }
    if (num == -1)
        return mb_error_set(err, MB_ERR_USAGE, "source '%s': a constant must be in [0, 1]", text);
    size_t len = strlen(text);
    if (len >= sizeof out->path)
        return mb_error_set(err, MB_ERR_USAGE, "source path too long (%zu bytes)", len);
    memcpy(out->path, text, len + 1);
    /* Peel known modifiers off the end; stop at the first suffix that is not one. */
    for (;;) {
        char *colon = strrchr(out->path, ':');
        if (!colon || colon == out->path)
            break;
        int m = modifier_of(colon + 1);
        if (m < 0)
            break;
        if (m == 4) {
            if (out->invert)
                return mb_error_set(err, MB_ERR_USAGE, "source '%s': ':invert' given twice", text);
            out->invert = 1;
        } else {
            if (out->channel >= 0)
                return mb_error_set(err, MB_ERR_USAGE, "source '%s': more than one channel selected", text);
            out->channel = m;
        }
        *colon = 0;
    }
    out->is_set = 1;
    return MB_OK;
}

static int same_file(const struct stat *a, const struct stat *b)
{
    return a->st_dev == b->st_dev && a->st_ino == b->st_ino;
}

static void clamp_unit(float *p, size_t n)
{
    for (size_t i = 0; i < n; ++i) {
        float v = p[i];
        p[i] = v > 0.0f ? (v < 1.0f ? v : 1.0f) : 0.0f;  /* NaN -> 0 */
    }
}

/* Reduces an interleaved image to the plane a source asks for (a channel or luminance). */
static void extract_plane(const mb_image *im, int chbase, int channel, float *plane)
{
    const size_t n = (size_t)im->width * (size_t)im->height;
    const int nc = im->channels;
    if (channel >= 0) {
        for (size_t i = 0; i < n; ++i)
            plane[i] = im->pixels[i * nc + (size_t)(channel - chbase)];
        return;
    }
    for (size_t i = 0; i < n; ++i) {
        const float *p = im->pixels + i * nc + (size_t)(0 - chbase);
        plane[i] = (p[0] == p[1] && p[1] == p[2])
                       ? p[0]
                       : MB_LUMA_R * p[0] + MB_LUMA_G * p[1] + MB_LUMA_B * p[2];
    }
}

typedef struct pack_image_source {
    const char *path;
    int width, height, channels, bits; /* bits per channel as stored */
    struct stat st;
} pack_image_source;

mb_result mb_pack(const char *out_path, const mb_pack_options *opts, mb_pack_stats *stats,
                  mb_error *err)
{
    static const mb_pack_options no_options;
    if (!opts)
        opts = &no_options;
    if (stats)
        memset(stats, 0, sizeof *stats);
    if (!out_path || !*out_path)
        return mb_error_set(err, MB_ERR_USAGE, "pack: no output path");
    const char *layout_name = opts->layout ? opts->layout : "hdrp-mask";
    const mb_layout *layout = mb_layout_find(layout_name);
    if (!layout)
        return mb_error_set(err, MB_ERR_USAGE,
                            "pack: unknown layout '%s' (hdrp-mask, hdrp-detail, gltf-orm)", layout_name);
    const int count = layout->channel_count;
    const int is_detail = !strcmp(layout->name, "hdrp-detail");

    /* Effective sources: the explicit ones plus the detail map's normal map and albedo. */
    mb_pack_source src[4];
    memcpy(src, opts->sources, sizeof src);
    for (int c = count; c < 4; ++c)
        if (src[c].is_set)
            return mb_error_set(err, MB_ERR_USAGE, "pack: layout %s has %d channels; %s is not used",
                                layout->name, count, slot_names[c]);
    for (int c = 0; c < count; ++c)
        if (src[c].is_set && !src[c].is_constant && !src[c].path[0])
            return mb_error_set(err, MB_ERR_USAGE, "pack: channel %s has an empty path", slot_names[c]);
    if ((opts->normal_map || opts->albedo || opts->normal_y_flip) && !is_detail)
        return mb_error_set(err, MB_ERR_USAGE,
                            "pack: a normal map, albedo or Y flip applies to the hdrp-detail layout, not %s",
                            layout->name);
    if (opts->normal_map) {
        if (src[1].is_set || src[3].is_set)
            return mb_error_set(err, MB_ERR_USAGE,
                                "pack: the normal map fills G (Y) and A (X); do not give G or A as well");
        if (strlen(opts->normal_map) >= MB_PACK_PATH_MAX)
            return mb_error_set(err, MB_ERR_USAGE, "pack: normal map path too long");
        for (int k = 0; k < 2; ++k) {
            mb_pack_source *s = &src[k == 0 ? 3 : 1];
            memset(s, 0, sizeof *s);
            s->is_set = 1;
            s->channel = k;  /* X = channel 0 -> A, Y = channel 1 -> G */
            strcpy(s->path, opts->normal_map);
        }
    }
    if (opts->normal_y_flip) {
        if (!src[1].is_set || src[1].is_constant)
            return mb_error_set(err, MB_ERR_USAGE, "pack: the Y flip needs a normal map (or an image for G)");
        src[1].invert = !src[1].invert;
    }
    if (opts->albedo) {
        if (src[0].is_set)
            return mb_error_set(err, MB_ERR_USAGE, "pack: the albedo fills R; do not give R as well");
        if (strlen(opts->albedo) >= MB_PACK_PATH_MAX)
            return mb_error_set(err, MB_ERR_USAGE, "pack: albedo path too long");
        memset(&src[0], 0, sizeof src[0]);
        src[0].is_set = 1;
        src[0].channel = -1;
        strcpy(src[0].path, opts->albedo);
    }

    /* Headers first: sizes, channel counts and the output-is-an-input check, before any decode. */
    pack_image_source files[4];
    int file_of[4] = {-1, -1, -1, -1};
    int file_count = 0;
    for (int c = 0; c < count; ++c) {
        if (!src[c].is_set || src[c].is_constant)
            continue;
        int f = 0;
        while (f < file_count && strcmp(files[f].path, src[c].path))
            ++f;
        if (f == file_count) {
            pack_image_source *fs = &files[file_count];
            fs->path = src[c].path;
            if (stat(fs->path, &fs->st) != 0)
                return mb_error_set(err, MB_ERR_INPUT, "%s: cannot read image: %s", fs->path,
                                    strerror(errno));
            mb_result r = mb_image_info(fs->path, &fs->width, &fs->height, &fs->channels, &fs->bits, err);
            if (r != MB_OK)
                return r;
            ++file_count;
        }
        file_of[c] = f;
        int ch = src[c].channel;
        if (ch >= files[f].channels)
            return mb_error_set(err, MB_ERR_INPUT, "%s: has %d channel%s; channel %c was asked for %s",
                                files[f].path, files[f].channels, files[f].channels == 1 ? "" : "s",
                                "rgba"[ch], slot_names[c]);
    }
    struct stat out_st;
    if (stat(out_path, &out_st) == 0)
        for (int f = 0; f < file_count; ++f)
            if (same_file(&out_st, &files[f].st))
                return mb_error_set(err, MB_ERR_USAGE,
                                    "%s: the output is also an input (%s); refusing to overwrite it",
                                    out_path, files[f].path);
    if (!opts->overwrite && stat(out_path, &out_st) == 0)
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: already exists (use --force to replace it)",
                            out_path);

    int width = opts->width, height = opts->height;
    const char *size_from = "the requested size";
    if ((width > 0) != (height > 0) || width < 0 || height < 0)
        return mb_error_set(err, MB_ERR_USAGE, "pack: invalid output size %d x %d", width, height);
    if (width == 0) {
        if (file_count == 0)
            return mb_error_set(err, MB_ERR_USAGE,
                                "pack: every channel is a constant; give the output size");
        width = files[0].width;
        height = files[0].height;
        size_from = files[0].path;
    }
    if (!opts->resize)
        for (int f = 0; f < file_count; ++f)
            if (files[f].width != width || files[f].height != height)
                return mb_error_set(err, MB_ERR_INPUT,
                                    "%s: is %d x %d but %s is %d x %d (sizes must match, or resize)",
                                    files[f].path, files[f].width, files[f].height, size_from, width,
                                    height);

    /* Mixed integer depths usually mean a source was exported wrongly (an 8-bit mask next to
     * 16-bit ones): refuse unless the caller asked for conversion. Float sources (EXR) carry no
     * quantisation and combine with any depth. */
    const pack_image_source *depth_from = NULL;
    for (int f = 0; f < file_count && !opts->resize; ++f) {
        if (files[f].bits == 0)
            continue;
        if (!depth_from)
            depth_from = &files[f];
        else if (files[f].bits != depth_from->bits)
            return mb_error_set(err, MB_ERR_INPUT,
                                "%s: has %d-bit channels but %s has %d-bit (depths must match, "
                                "or resize)", files[f].path, files[f].bits, depth_from->path,
                                depth_from->bits);
    }

    /* Decode each file once (only the channel range used), then one plane per output channel. */
    const size_t texels = (size_t)width * (size_t)height;
    float *planes[4] = {NULL, NULL, NULL, NULL};
    mb_result r = MB_OK;
    int images_resized = 0;
    for (int f = 0; f < file_count && r == MB_OK; ++f) {
        int lo = 4, hi = 0;
        for (int c = 0; c < count; ++c) {
            if (file_of[c] != f)
                continue;
            int ch = src[c].channel;
            int clo, chi;
            if (ch >= 0)
                clo = ch, chi = ch + 1;
            else if (files[f].channels >= 3)
                clo = 0, chi = 3;  /* luminance */
            else
                clo = 0, chi = 1, src[c].channel = 0;
            lo = clo < lo ? clo : lo;
            hi = chi > hi ? chi : hi;
        }
        mb_image im = {0};
        r = mb_image_read_channels(files[f].path, lo, hi, &im, err);
        if (r != MB_OK)
            break;
        if (im.width != width || im.height != height) {
            mb_image resized = {0};
            r = mb_image_resize(&im, width, height, &resized, err);
            mb_image_free(&im);
            if (r != MB_OK) {
                if (err) {
                    char why[sizeof err->message];
                    memcpy(why, err->message, sizeof why);
                    mb_error_set(err, r, "%s: %s", files[f].path, why);
                }
                break;
            }
            im = resized;
            ++images_resized;
        }
        for (int c = 0; c < count && r == MB_OK; ++c) {
            if (file_of[c] != f)
                continue;
            planes[c] = malloc(texels * sizeof(float));
            if (!planes[c]) {
                r = mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for a %d x %d plane",
                                 files[f].path, width, height);
                break;
            }
            extract_plane(&im, lo, src[c].channel, planes[c]);
            clamp_unit(planes[c], texels);
        }
        mb_image_free(&im);
    }

    if (r == MB_OK) {
        mb_slot_image slots;
        memset(&slots, 0, sizeof slots);
        slots.width = width;
        slots.height = height;
        slots.count = count;
        for (int c = 0; c < count; ++c) {
            mb_slot *s = &slots.slots[c];
            s->plane = planes[c];
            if (!src[c].is_set)
                s->constant = 0.5f;  /* the specification's default for every channel */
            else if (src[c].is_constant)
                s->constant = src[c].constant;
            s->transform = src[c].invert ? MB_XF_ONE_MINUS : MB_XF_IDENTITY;
        }
        r = mb_slots_write(out_path, &slots, &opts->write, err);
    }
    for (int c = 0; c < 4; ++c)
        free(planes[c]);
    if (r == MB_OK && stats) {
        stats->width = width;
        stats->height = height;
        stats->channels = count;
        stats->images_read = file_count;
        stats->images_resized = images_resized;
    }
    return r;
}
