/* pack.c - packs images and constants into one multi-channel map (the rules are in pack.h).
 * Each channel is a source expression (pack/source.c) over images only; the images are decoded
 * once per file (pack/source_images.c), each channel is evaluated into a plane, and the planes
 * are written row by row through pack/layout.c's slot writer. */
#define _POSIX_C_SOURCE 200809L
#include "maskbake/pack.h"

#include "pack/layout.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static const char *const slot_names[4] = {"R", "G", "B", "A"};

static int same_file(const struct stat *a, const struct stat *b)
{
    return a->st_dev == b->st_dev && a->st_ino == b->st_ino;
}

static void free_sources(mb_source_expr *src, int n)
{
    for (int c = 0; c < n; ++c)
        mb_source_free(&src[c]);
}

/* The effective source of every output channel: the given ones, then the detail map's normal
 * map (X -> A, Y -> G), Y flip and albedo. Unset channels keep node_count 0. */
static mb_result build_sources(const mb_pack_options *opts, const mb_layout *layout, int is_detail,
                               mb_source_expr src[4], mb_error *err)
{
    const int count = layout->channel_count;
    for (int c = count; c < 4; ++c)
        if (opts->sources[c])
            return mb_error_set(err, MB_ERR_USAGE, "pack: layout %s has %d channels; %s is not used",
                                layout->name, count, slot_names[c]);
    if ((opts->normal_map || opts->albedo || opts->normal_y_flip) && !is_detail)
        return mb_error_set(err, MB_ERR_USAGE,
                            "pack: a normal map, albedo or Y flip applies to the hdrp-detail layout, not %s",
                            layout->name);
    if (opts->normal_map && (opts->sources[1] || opts->sources[3]))
        return mb_error_set(err, MB_ERR_USAGE,
                            "pack: the normal map fills G (Y) and A (X); do not give G or A as well");
    if (opts->albedo && opts->sources[0])
        return mb_error_set(err, MB_ERR_USAGE, "pack: the albedo fills R; do not give R as well");
    const mb_source_parse_options po = {0, 1, NULL};
    mb_result r = MB_OK;
    for (int c = 0; c < count && r == MB_OK; ++c) {
        if (!opts->sources[c])
            continue;
        char why[sizeof err->message];
        mb_error e2 = {{0}};
        if ((r = mb_source_parse(opts->sources[c], &po, &src[c], NULL, &e2)) != MB_OK) {
            memcpy(why, e2.message, sizeof why);
            mb_error_set(err, r, "pack: channel %s: %s", slot_names[c], why);
        }
    }
    if (r == MB_OK && opts->normal_map) {
        if ((r = mb_source_from_image(opts->normal_map, 0, &src[3], err)) == MB_OK)
            r = mb_source_from_image(opts->normal_map, 1, &src[1], err);
    }
    if (r == MB_OK && opts->normal_y_flip) {
        if (!src[1].node_count || mb_source_is_constant(&src[1], NULL))
            r = mb_error_set(err, MB_ERR_USAGE, "pack: the Y flip needs a normal map (or an image for G)");
        else
            r = mb_source_invert(&src[1], err);
    }
    if (r == MB_OK && opts->albedo)
        r = mb_source_from_image(opts->albedo, -1, &src[0], err);
    if (r != MB_OK)
        free_sources(src, 4);
    return r;
}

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
    if (!layout) {
        char names[256] = "";
        for (const mb_layout *const *l = mb_layout_list(); *l; ++l)
            snprintf(names + strlen(names), sizeof names - strlen(names), "%s%s", l == mb_layout_list() ? "" : ", ",
                     (*l)->name);
        return mb_error_set(err, MB_ERR_USAGE, "pack: unknown layout '%s' (%s)", layout_name, names);
    }
    const int count = layout->channel_count;
    mb_source_expr src[4];
    memset(src, 0, sizeof src);
    mb_result r = build_sources(opts, layout, !strcmp(layout->name, "hdrp-detail"), src, err);
    if (r != MB_OK)
        return r;

    /* Headers first: sizes, channel counts and the output-is-an-input check, before any decode. */
    const mb_source_expr *used[4];
    for (int c = 0; c < 4; ++c)
        used[c] = &src[c];
    mb_source_image_set images;
    const mb_source_image_options io = {opts->width, opts->height, opts->resize};
    if ((opts->width > 0) != (opts->height > 0) || opts->width < 0 || opts->height < 0) {
        free_sources(src, 4);
        return mb_error_set(err, MB_ERR_USAGE, "pack: invalid output size %d x %d", opts->width, opts->height);
    }
    if ((r = mb_source_images_open(&images, used, count, &io, err)) != MB_OK) {
        free_sources(src, 4);
        return r;
    }
    struct stat out_st, in_st;
    const int out_exists = stat(out_path, &out_st) == 0;
    for (int f = 0; out_exists && f < images.file_count && r == MB_OK; ++f)
        if (stat(images.files[f].path, &in_st) == 0 && same_file(&out_st, &in_st))
            r = mb_error_set(err, MB_ERR_USAGE, "%s: the output is also an input (%s); refusing to overwrite it",
                             out_path, images.files[f].path);
    if (r == MB_OK && !opts->overwrite && out_exists)
        r = mb_error_set(err, MB_ERR_OUTPUT, "%s: already exists (use --force to replace it)", out_path);
    if (r == MB_OK && images.width == 0)
        r = mb_error_set(err, MB_ERR_USAGE, "pack: every channel is a constant; give the output size");
    if (r == MB_OK)
        r = mb_source_images_decode(&images, err);

    /* One plane per channel that is not a constant; constants stay slot constants. */
    const int width = images.width, height = images.height;
    float *planes[4] = {NULL, NULL, NULL, NULL};
    mb_source_inputs in;
    memset(&in, 0, sizeof in);
    in.width = width;
    in.height = height;
    in.images = &images;
    mb_slot_image slots;
    memset(&slots, 0, sizeof slots);
    slots.width = width;
    slots.height = height;
    slots.count = count;
    for (int c = 0; c < count && r == MB_OK; ++c) {
        mb_slot *s = &slots.slots[c];
        s->transform = MB_XF_IDENTITY;
        if (!src[c].node_count) {
            s->constant = 0.5f; /* the specification's default for every channel */
        } else if (!mb_source_is_constant(&src[c], &s->constant)) {
            if (!(planes[c] = malloc((size_t)width * (size_t)height * sizeof(float))))
                r = mb_error_set(err, MB_ERR_NOMEM, "pack: out of memory for a %d x %d plane", width, height);
            else
                r = mb_source_eval_plane(&src[c], &in, planes[c], err);
            s->plane = planes[c];
        }
    }
    if (r == MB_OK)
        r = mb_slots_write(out_path, &slots, &opts->write, err);
    if (r == MB_OK && stats) {
        stats->width = width;
        stats->height = height;
        stats->channels = count;
        stats->images_read = images.file_count;
        stats->images_resized = images.files_resized;
    }
    for (int c = 0; c < 4; ++c)
        free(planes[c]);
    mb_source_images_free(&images);
    free_sources(src, 4);
    return r;
}
