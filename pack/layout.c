/* layout.c - channels, the built-in packed layouts (a table: data, not code) and the one
 * function that interleaves planes into rows. */
#include "pack/layout.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Name and neutral value per channel. Neutral is the value that changes nothing: the
 * specification's 0.5 for the mask and detail channels ("The default expected value of each
 * channel is 0.5"; 0.5 is also a flat normal's X and Y), 1 for AO, i.e. unoccluded, and 1 for
 * normal Z (a flat normal is (0.5, 0.5, 1) encoded). */
static const struct {
    const char *name;
    float neutral;
} channel_info[MB_CH_COUNT] = {
    [MB_CH_METALLIC] = {"metallic", 0.5f},
    [MB_CH_AO] = {"ao", 1.0f},
    [MB_CH_DETAIL_MASK] = {"detail_mask", 0.5f},
    [MB_CH_SMOOTHNESS] = {"smoothness", 0.5f},
    [MB_CH_ALBEDO_DESATURATED] = {"albedo_desaturated", 0.5f},
    [MB_CH_NORMAL_X] = {"normal_x", 0.5f},
    [MB_CH_NORMAL_Y] = {"normal_y", 0.5f},
    [MB_CH_DETAIL_SMOOTHNESS] = {"detail_smoothness", 0.5f},
    [MB_CH_NORMAL_Z] = {"normal_z", 1.0f},
};

/* The HDRP tables of the specification, and glTF's metallicRoughness + occlusion in one image
 * (G is perceptual roughness = 1 - smoothness). */
static const mb_layout layout_hdrp_mask = {
    "hdrp-mask", 4,
    {{MB_CH_METALLIC, MB_XF_IDENTITY}, {MB_CH_AO, MB_XF_IDENTITY},
     {MB_CH_DETAIL_MASK, MB_XF_IDENTITY}, {MB_CH_SMOOTHNESS, MB_XF_IDENTITY}}};
static const mb_layout layout_hdrp_detail = {
    "hdrp-detail", 4,
    {{MB_CH_ALBEDO_DESATURATED, MB_XF_IDENTITY}, {MB_CH_NORMAL_Y, MB_XF_IDENTITY},
     {MB_CH_DETAIL_SMOOTHNESS, MB_XF_IDENTITY}, {MB_CH_NORMAL_X, MB_XF_IDENTITY}}};
static const mb_layout layout_gltf_orm = {
    "gltf-orm", 3,
    {{MB_CH_AO, MB_XF_IDENTITY}, {MB_CH_SMOOTHNESS, MB_XF_ONE_MINUS},
     {MB_CH_METALLIC, MB_XF_IDENTITY}, {MB_CH_METALLIC, MB_XF_IDENTITY}}};

/* A tangent-space normal map: X, Y, Z remapped v * 0.5 + 0.5 (Y per the bake's convention). */
static const mb_layout layout_normal = {
    "normal", 3,
    {{MB_CH_NORMAL_X, MB_XF_IDENTITY}, {MB_CH_NORMAL_Y, MB_XF_IDENTITY},
     {MB_CH_NORMAL_Z, MB_XF_IDENTITY}, {MB_CH_NORMAL_Z, MB_XF_IDENTITY}}};

static const mb_layout *const builtin_layouts[] = {&layout_hdrp_mask, &layout_hdrp_detail,
                                                   &layout_gltf_orm, &layout_normal, NULL};

const char *mb_channel_name(mb_channel ch)
{
    return (unsigned)ch < MB_CH_COUNT ? channel_info[ch].name : "unknown";
}

float mb_channel_neutral(mb_channel ch)
{
    return (unsigned)ch < MB_CH_COUNT ? channel_info[ch].neutral : 0.5f;
}

static int equal_nocase(const char *a, size_t alen, const char *b)
{
    size_t blen = strlen(b);
    if (alen != blen)
        return 0;
    for (size_t i = 0; i < alen; ++i)
        if (tolower((unsigned char)a[i]) != tolower((unsigned char)b[i]))
            return 0;
    return 1;
}

static mb_channel channel_from_span(const char *s, size_t n)
{
    for (int c = 0; c < MB_CH_COUNT; ++c)
        if (equal_nocase(s, n, channel_info[c].name))
            return (mb_channel)c;
    return MB_CH_COUNT;
}

mb_channel mb_channel_from_name(const char *name)
{
    return name ? channel_from_span(name, strlen(name)) : MB_CH_COUNT;
}

void mb_channel_set_init(mb_channel_set *set, int width, int height)
{
    memset(set, 0, sizeof *set);
    set->width = width;
    set->height = height;
    for (int c = 0; c < MB_CH_COUNT; ++c)
        set->constants[c] = channel_info[c].neutral;
}

const mb_layout *mb_layout_find(const char *name)
{
    if (!name)
        return NULL;
    for (const mb_layout *const *l = builtin_layouts; *l; ++l)
        if (!strcmp((*l)->name, name))
            return *l;
    return NULL;
}

const mb_layout *const *mb_layout_list(void)
{
    return builtin_layouts;
}

static float apply_transform(mb_transform t, float v)
{
    return t == MB_XF_ONE_MINUS ? 1.0f - v : v;
}

void mb_slots_compose_row(const mb_slot_image *image, int y, float *row)
{
    const int w = image->width, n = image->count;
    const size_t base = (size_t)y * (size_t)w;
    for (int c = 0; c < n; ++c) {
        const mb_slot *s = &image->slots[c];
        if (s->plane) {
            const float *p = s->plane + base;
            if (s->transform == MB_XF_ONE_MINUS)
                for (int x = 0; x < w; ++x)
                    row[(size_t)x * n + c] = 1.0f - p[x];
            else
                for (int x = 0; x < w; ++x)
                    row[(size_t)x * n + c] = p[x];
        } else {
            const float v = apply_transform(s->transform, s->constant);
            for (int x = 0; x < w; ++x)
                row[(size_t)x * n + c] = v;
        }
    }
}

static void slots_row(void *user, int y, float *row)
{
    mb_slots_compose_row((const mb_slot_image *)user, y, row);
}

mb_result mb_slots_write(const char *path, const mb_slot_image *image,
                         const mb_image_write_options *opts, mb_error *err)
{
    if (image->count < 1 || image->count > 4)
        return mb_error_set(err, MB_ERR_USAGE, "%s: a packed image has 1 to 4 channels, not %d",
                            path, image->count);
    return mb_image_write_rows(path, image->width, image->height, image->count, slots_row,
                               (void *)image, opts, err);
}

void mb_custom_layout_from(const mb_layout *layout, mb_custom_layout *out)
{
    memset(out, 0, sizeof *out);
    strncpy(out->name, layout->name, sizeof out->name - 1);
    out->channel_count = layout->channel_count;
    for (int c = 0; c < layout->channel_count && c < 4; ++c)
        out->slots[c].channel = layout->channels[c];
}

void mb_custom_layout_bind(const mb_custom_layout *layout, const mb_channel_set *set,
                           mb_slot_image *out)
{
    memset(out, 0, sizeof *out);
    out->width = set->width;
    out->height = set->height;
    out->count = layout->channel_count;
    for (int c = 0; c < layout->channel_count && c < 4; ++c) {
        const mb_custom_slot *cs = &layout->slots[c];
        mb_slot *s = &out->slots[c];
        if (cs->is_constant) {
            s->constant = cs->constant;
            s->transform = MB_XF_IDENTITY;
        } else {
            mb_channel ch = cs->channel.source;
            s->plane = (unsigned)ch < MB_CH_COUNT ? set->planes[ch] : NULL;
            s->constant = (unsigned)ch < MB_CH_COUNT ? set->constants[ch] : 0.5f;
            s->transform = cs->channel.transform;
        }
    }
}

void mb_layout_compose_row(const mb_layout *layout, const mb_channel_set *set, int y, float *row)
{
    mb_custom_layout custom;
    mb_slot_image slots;
    mb_custom_layout_from(layout, &custom);
    mb_custom_layout_bind(&custom, set, &slots);
    mb_slots_compose_row(&slots, y, row);
}

mb_result mb_custom_layout_write(const char *path, const mb_custom_layout *layout,
                                 const mb_channel_set *set, const mb_image_write_options *opts,
                                 mb_error *err)
{
    mb_slot_image slots;
    mb_custom_layout_bind(layout, set, &slots);
    return mb_slots_write(path, &slots, opts, err);
}

mb_result mb_layout_write(const char *path, const mb_layout *layout, const mb_channel_set *set,
                          const mb_image_write_options *opts, mb_error *err)
{
    if (!layout)
        return mb_error_set(err, MB_ERR_USAGE, "%s: no layout given", path);
    mb_custom_layout custom;
    mb_custom_layout_from(layout, &custom);
    return mb_custom_layout_write(path, &custom, set, opts, err);
}

/* Parses one entry [begin, end) of a layout description into slot. */
static mb_result parse_entry(const char *text, const char *b, const char *e, mb_custom_slot *slot,
                             mb_error *err)
{
    while (b < e && isspace((unsigned char)*b))
        ++b;
    while (e > b && isspace((unsigned char)e[-1]))
        --e;
    const int len = (int)(e - b);
    memset(slot, 0, sizeof *slot);
    if (len == 0)
        return mb_error_set(err, MB_ERR_USAGE, "layout '%s': empty entry", text);

    char num[64];
    if (len < (int)sizeof num && (isdigit((unsigned char)*b) || *b == '.')) {
        memcpy(num, b, (size_t)len);
        num[len] = 0;
        char *end = NULL;
        errno = 0;
        double v = strtod(num, &end);
        if (errno || *end || !isfinite(v) || v < 0.0 || v > 1.0)
            return mb_error_set(err, MB_ERR_USAGE,
                                "layout '%s': '%s' is not a constant in [0, 1]", text, num);
        slot->is_constant = 1;
        slot->constant = (float)v;
        return MB_OK;
    }

    const char *colon = memchr(b, ':', (size_t)len);
    const char *name_end = colon ? colon : e;
    mb_transform xf = MB_XF_IDENTITY;
    if (colon) {
        if (!equal_nocase(colon + 1, (size_t)(e - colon - 1), "invert"))
            return mb_error_set(err, MB_ERR_USAGE,
                                "layout '%s': unknown modifier '%.*s' (only ':invert')", text,
                                (int)(e - colon - 1), colon + 1);
        xf = MB_XF_ONE_MINUS;
    }
    mb_channel ch = channel_from_span(b, (size_t)(name_end - b));
    if (ch == MB_CH_COUNT && equal_nocase(b, (size_t)(name_end - b), "roughness")) {
        ch = MB_CH_SMOOTHNESS;
        xf = xf == MB_XF_ONE_MINUS ? MB_XF_IDENTITY : MB_XF_ONE_MINUS;
    }
    if (ch == MB_CH_COUNT)
        return mb_error_set(err, MB_ERR_USAGE,
                            "layout '%s': unknown channel '%.*s' (metallic, ao, detail_mask, "
                            "smoothness, roughness, albedo_desaturated, normal_x, normal_y, "
                            "normal_z, detail_smoothness, or a constant)",
                            text, (int)(name_end - b), b);
    slot->channel.source = ch;
    slot->channel.transform = xf;
    return MB_OK;
}

mb_result mb_layout_parse(const char *text, mb_custom_layout *out, mb_error *err)
{
    memset(out, 0, sizeof *out);
    if (!text)
        return mb_error_set(err, MB_ERR_USAGE, "layout: no description given");
    const mb_layout *builtin = mb_layout_find(text);
    if (builtin) {
        mb_custom_layout_from(builtin, out);
        return MB_OK;
    }
    int count = 0;
    const char *b = text;
    for (;;) {
        const char *e = strchr(b, ',');
        if (!e)
            e = b + strlen(b);
        if (count == 4)
            return mb_error_set(err, MB_ERR_USAGE, "layout '%s': more than 4 channels", text);
        mb_result r = parse_entry(text, b, e, &out->slots[count], err);
        if (r != MB_OK) {
            memset(out, 0, sizeof *out);
            return r;
        }
        ++count;
        if (!*e)
            break;
        b = e + 1;
    }
    out->channel_count = count;
    strcpy(out->name, "custom");
    return MB_OK;
}
