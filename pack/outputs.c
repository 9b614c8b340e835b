/* outputs.c - channel sources onto layouts: slot resolution, the signals a set of outputs
 * needs, and evaluation (each distinct source once) and writing. The rules are in outputs.h. */
#define _POSIX_C_SOURCE 200809L
#include "maskbake/outputs.h"

#include "pack/image_oiio.h"
#include "pack/layout.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

mb_result mb_channel_sources_init(mb_channel_sources *s, mb_error *err)
{
    memset(s, 0, sizeof *s);
    mb_result r = MB_OK;
    for (int c = 0; c < MB_CH_COUNT && r == MB_OK; ++c) {
        switch ((mb_channel)c) {
        case MB_CH_AO: r = mb_source_from_signal(MB_SIG_AO, &s->source[c], err); break;
        case MB_CH_NORMAL_X: r = mb_source_from_signal(MB_SIG_NORMAL_X, &s->source[c], err); break;
        case MB_CH_NORMAL_Y: r = mb_source_from_signal(MB_SIG_NORMAL_Y, &s->source[c], err); break;
        case MB_CH_NORMAL_Z: r = mb_source_from_signal(MB_SIG_NORMAL_Z, &s->source[c], err); break;
        default: r = mb_source_from_constant(mb_channel_neutral((mb_channel)c), &s->source[c], err); break;
        }
    }
    if (r != MB_OK)
        mb_channel_sources_free(s);
    return r;
}

void mb_channel_sources_set(mb_channel_sources *s, mb_channel ch, mb_source_expr *e)
{
    mb_source_free(&s->source[ch]);
    s->source[ch] = *e;
    s->given[ch] = 1;
    memset(e, 0, sizeof *e);
}

void mb_channel_sources_free(mb_channel_sources *s)
{
    for (int c = 0; c < MB_CH_COUNT; ++c)
        mb_source_free(&s->source[c]);
    memset(s, 0, sizeof *s);
}

void mb_output_free(mb_output *o)
{
    free(o->path);
    free(o->name);
    for (int c = 0; c < 4; ++c)
        mb_source_free(&o->overrides[c]);
    memset(o, 0, sizeof *o);
}

/* The built-in outputs: a built-in layout, or (layout NULL) the slots' own sources, with the
 * default pixel format and dither of the file. */
static const struct {
    const char *name, *alias, *layout, *file;
    const char *slots[4];       /* with layout NULL: each slot's source */
    mb_pixel_format format;     /* MB_FORMAT_DEFAULT: the file type's (and --depth's) */
    int no_dither;              /* labels, not levels: plain rounding */
} builtin_outputs[] = {
    {"mask", "hdrp-mask", "hdrp-mask", "mask.png", {NULL}, MB_FORMAT_DEFAULT, 0},
    {"orm", "gltf-orm", "gltf-orm", "orm.png", {NULL}, MB_FORMAT_DEFAULT, 0},
    {"normal", NULL, "normal", "normal.png", {NULL}, MB_FORMAT_DEFAULT, 0},
    {"detail", "hdrp-detail", "hdrp-detail", "detail.png", {NULL}, MB_FORMAT_DEFAULT, 0},
    {"bent-normal", NULL, NULL, "bent_normal.png", {"bent-normal.x", "bent-normal.y", "bent-normal.z"},
     MB_FORMAT_DEFAULT, 0},
    {"thickness", NULL, NULL, "thickness.png", {"thickness"}, MB_FORMAT_DEFAULT, 0},
    {"height", NULL, NULL, "height.png", {"height"}, MB_FORMAT_U16, 0},
    {"object-normal", NULL, NULL, "object_normal.png", {"object-normal.x", "object-normal.y", "object-normal.z"},
     MB_FORMAT_DEFAULT, 0},
    {"position", NULL, NULL, "position.png", {"position.x", "position.y", "position.z"}, MB_FORMAT_U16, 0},
    {"id", NULL, NULL, "id.png", {"id.r", "id.g", "id.b"}, MB_FORMAT_U8, 1},
};
#define BUILTIN_COUNT (sizeof builtin_outputs / sizeof builtin_outputs[0])

/* HDRP Lit's maps under the names of the shader's properties (_MaskMap, _NormalMap, ...). */
static const mb_output_group_entry hdrp_lit[] = {
    {"mask", "MaskMap.png"},         {"normal", "NormalMap.png"}, {"bent-normal", "BentNormalMap.png"},
    {"height", "HeightMap.png"},     {"thickness", "ThicknessMap.png"}, {"detail", "DetailMap.png"},
};

const mb_output_group_entry *mb_output_group(const char *name, int *count)
{
    if (name && !strcmp(name, "hdrp-lit")) {
        *count = (int)(sizeof hdrp_lit / sizeof hdrp_lit[0]);
        return hdrp_lit;
    }
    *count = 0;
    return NULL;
}

/* The table entry of a built-in output or its alias, or -1. */
static int builtin_index(const char *name)
{
    for (size_t i = 0; name && i < BUILTIN_COUNT; ++i)
        if (!strcmp(name, builtin_outputs[i].name) || (builtin_outputs[i].alias && !strcmp(name, builtin_outputs[i].alias)))
            return (int)i;
    return -1;
}

/* The layout of entry i: the built-in one, or as many slots as it has sources (placeholders
 * that its overrides fill), named after the output. */
static void builtin_layout(int i, mb_custom_layout *layout)
{
    if (builtin_outputs[i].layout) {
        mb_custom_layout_from(mb_layout_find(builtin_outputs[i].layout), layout);
        return;
    }
    memset(layout, 0, sizeof *layout);
    snprintf(layout->name, sizeof layout->name, "%s", builtin_outputs[i].name);
    for (int c = 0; c < 4; ++c) {
        layout->slots[c].is_constant = 1;
        layout->slots[c].constant = 0.5f;
        layout->channel_count += builtin_outputs[i].slots[c] != NULL;
    }
}

int mb_output_builtin(const char *name, mb_custom_layout *layout, const char **file_name)
{
    const int i = builtin_index(name);
    if (i < 0)
        return 0;
    if (layout)
        builtin_layout(i, layout);
    if (file_name)
        *file_name = builtin_outputs[i].file;
    return 1;
}

mb_result mb_output_builtin_init(const char *name, mb_output *o, mb_error *err)
{
    const int i = builtin_index(name);
    if (i < 0)
        return mb_error_set(err, MB_ERR_USAGE, "unknown output '%s'", name ? name : "(null)");
    builtin_layout(i, &o->layout);
    o->write.format = builtin_outputs[i].format;
    o->no_dither = builtin_outputs[i].no_dither;
    for (int c = 0; c < 4; ++c) {
        mb_source_free(&o->overrides[c]);
        if (builtin_outputs[i].slots[c]) {
            const mb_source_parse_options po = {0, 0, NULL};
            mb_result r = mb_source_parse(builtin_outputs[i].slots[c], &po, &o->overrides[c], NULL, err);
            if (r != MB_OK)
                return r;
        }
    }
    return MB_OK;
}

const char *const *mb_output_builtin_names(void)
{
    static const char *names[2 * BUILTIN_COUNT + 2];
    size_t n = 0;
    for (size_t i = 0; i < BUILTIN_COUNT; ++i) {
        names[n++] = builtin_outputs[i].name;
        if (builtin_outputs[i].alias)
            names[n++] = builtin_outputs[i].alias;
    }
    names[n++] = "hdrp-lit";
    names[n] = NULL;
    return names;
}

int mb_output_slot_is_smoothness(const mb_custom_layout *layout, int c)
{
    const mb_custom_slot *s = &layout->slots[c];
    return !s->is_constant && s->channel.source == MB_CH_SMOOTHNESS && s->channel.transform == MB_XF_IDENTITY;
}

const mb_source_expr *mb_output_slot_source(const mb_output *o, int c, const mb_channel_sources *s,
                                            mb_transform *transform, float *constant)
{
    *transform = MB_XF_IDENTITY;
    *constant = 0.5f;
    if (o->overrides[c].node_count)
        return &o->overrides[c];
    const mb_custom_slot *slot = &o->layout.slots[c];
    if (slot->is_constant) {
        *constant = slot->constant;
        return NULL;
    }
    *transform = slot->channel.transform;
    return (unsigned)slot->channel.source < MB_CH_COUNT ? &s->source[slot->channel.source] : NULL;
}

mb_signal_set mb_outputs_signals(const mb_output *outputs, int count, const mb_channel_sources *s)
{
    mb_signal_set bits = 0;
    for (int i = 0; i < count; ++i)
        for (int c = 0; c < outputs[i].layout.channel_count; ++c) {
            mb_transform xf;
            float k;
            const mb_source_expr *e = mb_output_slot_source(&outputs[i], c, s, &xf, &k);
            if (e)
                bits |= e->signals;
        }
    return bits;
}

int mb_outputs_sources(const mb_output *outputs, int count, const mb_channel_sources *s,
                       const mb_source_expr **list, int cap)
{
    int n = 0;
    for (int i = 0; i < count; ++i)
        for (int c = 0; c < outputs[i].layout.channel_count; ++c) {
            mb_transform xf;
            float k;
            const mb_source_expr *e = mb_output_slot_source(&outputs[i], c, s, &xf, &k);
            if (!e)
                continue;
            int seen = 0;
            for (int j = 0; j < n && j < cap && !seen; ++j)
                seen = list[j] == e;
            if (seen)
                continue;
            if (n < cap)
                list[n] = e;
            ++n;
        }
    return n;
}

/* The planes evaluated so far, keyed by the source they came from. */
typedef struct plane_cache {
    int count;
    const mb_source_expr **keys;
    float **planes;
} plane_cache;

static void cache_free(plane_cache *c)
{
    for (int i = 0; i < c->count; ++i)
        free(c->planes[i]);
    free(c->keys);
    free(c->planes);
    memset(c, 0, sizeof *c);
}

/* The plane of e, evaluated on first use. A bare signal is read in place (signals are in
 * [0, 1] already), so the default outputs hold no copy of the baked planes. */
static mb_result cache_plane(plane_cache *c, const mb_source_expr *e, const mb_source_inputs *in,
                             const float **out, mb_error *err)
{
    if (e->node_count == 1 && e->nodes[0].op == MB_SRC_SIGNAL) {
        mb_result r = mb_source_check_inputs(e, in, err);
        *out = in->signals[e->nodes[0].signal];
        return r;
    }
    for (int i = 0; i < c->count; ++i)
        if (c->keys[i] == e) {
            *out = c->planes[i];
            return MB_OK;
        }
    const mb_source_expr **keys = realloc(c->keys, (size_t)(c->count + 1) * sizeof *keys);
    if (keys)
        c->keys = keys;
    float **planes = realloc(c->planes, (size_t)(c->count + 1) * sizeof *planes);
    if (planes)
        c->planes = planes;
    float *plane = keys && planes ? malloc((size_t)in->width * (size_t)in->height * sizeof *plane) : NULL;
    if (!plane)
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory for a %d x %d plane", in->width, in->height);
    mb_result r = mb_source_eval_plane(e, in, plane, err);
    if (r != MB_OK) {
        free(plane);
        return r;
    }
    c->keys[c->count] = e;
    c->planes[c->count++] = plane;
    *out = plane;
    return MB_OK;
}

static void slots_row(void *user, int y, float *row)
{
    mb_slots_compose_row((const mb_slot_image *)user, y, row);
}

/* Composes the slots at the bake's size, resamples to the output's, and writes. */
static mb_result write_resized(const mb_output *o, const mb_slot_image *slots, const mb_image_write_options *opts,
                               mb_error *err)
{
    const size_t w = (size_t)slots->width, n = (size_t)slots->count;
    mb_image full = {slots->width, slots->height, slots->count, malloc(w * (size_t)slots->height * n * sizeof(float))};
    if (!full.pixels)
        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory composing %d x %d", o->name, slots->width,
                            slots->height);
    for (int y = 0; y < slots->height; ++y)
        slots_row((void *)slots, y, full.pixels + (size_t)y * w * n);
    mb_image small = {0};
    mb_result r = mb_image_resize(&full, o->width, o->height, &small, err);
    mb_image_free(&full);
    if (r != MB_OK)
        return r;
    const size_t values = (size_t)small.width * (size_t)small.height * (size_t)small.channels;
    for (size_t i = 0; i < values; ++i) {
        float v = small.pixels[i];
        small.pixels[i] = v > 0.0f ? (v < 1.0f ? v : 1.0f) : 0.0f; /* the filter rings past [0, 1] */
    }
    r = mb_image_write(o->path, &small, opts, err);
    mb_image_free(&small);
    return r;
}

/* o's write options, with 8-bit PNG rows unfiltered unless a slot carries a normal component:
 * baked AO and masks are noisy or constant, where libpng's per-row filter choice costs time and
 * size (Suzanne at 2048², level 6: the mask map 46% faster to encode and 43% smaller, the ORM
 * map 17% and 25%), while a normal map's smooth rows predict well (unfiltered: 32% larger). */
static mb_image_write_options write_options(const mb_output *o)
{
    mb_image_write_options w = o->write;
    int smooth = 0;
    for (int c = 0; c < o->layout.channel_count; ++c) {
        const mb_custom_slot *slot = &o->layout.slots[c];
        const mb_channel ch = slot->channel.source;
        smooth |= !slot->is_constant && !o->overrides[c].node_count &&
                  (ch == MB_CH_NORMAL_X || ch == MB_CH_NORMAL_Y || ch == MB_CH_NORMAL_Z);
    }
    w.png_unfiltered = !smooth && (w.format == MB_FORMAT_DEFAULT || w.format == MB_FORMAT_U8);
    return w;
}

mb_result mb_outputs_write(const mb_output *outputs, int count, const mb_channel_sources *s,
                           const mb_source_inputs *in, mb_error *err)
{
    /* Planes first (one cache, shared by every output), then the files: encoding a PNG is one
     * zlib stream, so several outputs are written at once, each on its own thread. */
    plane_cache cache;
    memset(&cache, 0, sizeof cache);
    mb_slot_image *slots = count > 0 ? calloc((size_t)count, sizeof *slots) : NULL;
    mb_error *errs = count > 0 ? calloc((size_t)count, sizeof *errs) : NULL;
    mb_result *results = count > 0 ? calloc((size_t)count, sizeof *results) : NULL;
    mb_result r = MB_OK;
    if (count > 0 && (!slots || !errs || !results))
        r = mb_error_set(err, MB_ERR_NOMEM, "out of memory for the outputs");
    for (int i = 0; i < count && r == MB_OK; ++i) {
        const mb_output *o = &outputs[i];
        slots[i].width = in->width;
        slots[i].height = in->height;
        slots[i].count = o->layout.channel_count;
        for (int c = 0; c < slots[i].count && r == MB_OK; ++c) {
            mb_slot *slot = &slots[i].slots[c];
            const mb_source_expr *e = mb_output_slot_source(o, c, s, &slot->transform, &slot->constant);
            if (e && !mb_source_is_constant(e, &slot->constant))
                r = cache_plane(&cache, e, in, &slot->plane, err);
        }
    }
    if (r == MB_OK) {
        const int threads = in->threads > 1 ? (in->threads < count ? in->threads : count) : 1;
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1) if (threads > 1)
        for (int i = 0; i < count; ++i) {
            const mb_output *o = &outputs[i];
            const mb_image_write_options w = write_options(o);
            results[i] = o->width && (o->width != in->width || o->height != in->height)
                             ? write_resized(o, &slots[i], &w, &errs[i])
                             : mb_slots_write(o->path, &slots[i], &w, &errs[i]);
        }
        for (int i = 0; i < count && r == MB_OK; ++i) /* the first failure in output order */
            if ((r = results[i]) != MB_OK && err)
                *err = errs[i];
    }
    free(slots);
    free(errs);
    free(results);
    cache_free(&cache);
    return r;
}
