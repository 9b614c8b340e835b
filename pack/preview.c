/* preview.c - the preview sheet: its layout as data (pure), and the one call that reads a
 * bake's images and draws the sheet through the canvas functions of pack/image_oiio.h. */
#include "maskbake/preview.h"

#include "pack/image_oiio.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

/* ---------------------------------------------------------------- roles and labels */

/* File stems the sheet knows; any other image is a MB_PREVIEW_MAP without channel meanings. */
static const struct {
    const char *stem;
    mb_preview_role role;
    const char *layout; /* MB_PREVIEW_MAP: a built-in layout name */
    const char *unit;   /* MB_PREVIEW_HEAT */
} known_stems[] = {
    {"mask", MB_PREVIEW_MAP, "hdrp-mask", NULL},
    {"orm", MB_PREVIEW_MAP, "gltf-orm", NULL},
    {"detail", MB_PREVIEW_MAP, "hdrp-detail", NULL},
    {"normal", MB_PREVIEW_NORMAL, NULL, NULL},
    {"coverage", MB_PREVIEW_COVERAGE, NULL, NULL},
    {"miss", MB_PREVIEW_MISS, NULL, NULL},
    {"ao_rays", MB_PREVIEW_HEAT, NULL, "rays/texel"},
    {"ao_error", MB_PREVIEW_HEAT, NULL, "AO error"},
    {"preview", MB_PREVIEW_NONE, NULL, NULL},
};

static const char *const image_extensions[] = {".png", ".exr", ".tif", ".tiff", ".tga"};

static const char *base_name(const char *path)
{
    const char *slash = strrchr(path, '/');
    return slash ? slash + 1 : path;
}

mb_preview_role mb_preview_role_of(const char *name, const mb_layout **layout, const char **unit)
{
    if (layout)
        *layout = NULL;
    if (unit)
        *unit = NULL;
    if (!name)
        return MB_PREVIEW_NONE;
    name = base_name(name);
    const char *dot = strrchr(name, '.');
    if (!dot || dot == name)
        return MB_PREVIEW_NONE;
    int image = 0;
    for (size_t i = 0; i < sizeof image_extensions / sizeof *image_extensions; ++i)
        image |= !strcasecmp(dot, image_extensions[i]);
    if (!image)
        return MB_PREVIEW_NONE;
    const size_t stem = (size_t)(dot - name);
    for (size_t i = 0; i < sizeof known_stems / sizeof *known_stems; ++i) {
        if (strlen(known_stems[i].stem) != stem || strncmp(known_stems[i].stem, name, stem))
            continue;
        if (layout && known_stems[i].layout)
            *layout = mb_layout_find(known_stems[i].layout);
        if (unit)
            *unit = known_stems[i].unit;
        return known_stems[i].role;
    }
    return MB_PREVIEW_MAP;
}

/* What channel c of an image holds: the layout's channel (roughness for 1 - smoothness, as
 * gltf-orm's G), the normal map's component, or NULL when unknown. */
static const char *channel_meaning(const mb_preview_image *im, int c, char *buf, size_t size)
{
    if (im->role == MB_PREVIEW_NORMAL)
        return c < 3 ? mb_signal_name((mb_signal)(MB_SIG_NORMAL_X + c)) : NULL;
    if (!im->layout || c >= im->layout->channel_count)
        return NULL;
    const mb_layout_channel *lc = &im->layout->channels[c];
    if (lc->transform != MB_XF_ONE_MINUS)
        return mb_channel_name(lc->source);
    if (lc->source == MB_CH_SMOOTHNESS)
        return "roughness";
    snprintf(buf, size, "1-%s", mb_channel_name(lc->source));
    return buf;
}

static int has_text(const char *s)
{
    return s && *s;
}

/* ---------------------------------------------------------------- layout */

void mb_preview_fit(int width, int height, int box_w, int box_h, int *out_w, int *out_h)
{
    double s = fmin((double)box_w / (width > 0 ? width : 1), (double)box_h / (height > 0 ? height : 1));
    long w = lround(width * s), h = lround(height * s);
    *out_w = (int)(w < 1 ? 1 : w > box_w ? box_w : w);
    *out_h = (int)(h < 1 ? 1 : h > box_h ? box_h : h);
}

/* One box of the sheet before placement. */
typedef struct pending_tile {
    mb_preview_tile tile;
    int source_w, source_h; /* the picture's source size (its aspect) */
    int span;               /* boxes wide */
} pending_tile;

typedef struct layout_state {
    mb_preview_sheet *sheet;
    int capacity;  /* tiles allocated in sheet->tiles */
    int band_h, y; /* the label band's height; the top of the next row */
    mb_error *err;
} layout_state;

static mb_result add_tile(layout_state *st, const pending_tile *p, int *x, int *row_h)
{
    mb_preview_sheet *sh = st->sheet;
    if (sh->tile_count == st->capacity) {
        const int capacity = st->capacity ? 2 * st->capacity : 32;
        mb_preview_tile *grown = realloc(sh->tiles, (size_t)capacity * sizeof *grown);
        if (!grown)
            return mb_error_set(st->err, MB_ERR_NOMEM, "preview: out of memory for %d tiles", capacity);
        sh->tiles = grown;
        st->capacity = capacity;
    }
    const int n = sh->tile;
    mb_preview_tile *t = &sh->tiles[sh->tile_count++];
    *t = p->tile;
    const int box_w = p->span * n + (p->span - 1) * MB_PREVIEW_GAP;
    t->label_band = (mb_preview_rect){*x, st->y, box_w, st->band_h};
    int pw, ph;
    mb_preview_fit(p->source_w, p->source_h, box_w, n, &pw, &ph);
    t->picture = (mb_preview_rect){*x, st->y + st->band_h, pw, ph};
    *x += box_w + MB_PREVIEW_GAP;
    if (st->band_h + ph > *row_h)
        *row_h = st->band_h + ph;
    return MB_OK;
}

/* Places a row of tiles at the current y and moves y below it. */
static mb_result place_row(layout_state *st, const pending_tile *row, int count)
{
    int x = MB_PREVIEW_MARGIN, row_h = 0;
    for (int i = 0; i < count; ++i) {
        mb_result r = add_tile(st, &row[i], &x, &row_h);
        if (r != MB_OK)
            return r;
    }
    st->y += row_h + MB_PREVIEW_GAP;
    return MB_OK;
}

static pending_tile channel_tile(const mb_preview_image *im, int index, int c)
{
    pending_tile p;
    memset(&p, 0, sizeof p);
    p.tile.kind = MB_TILE_GRAY;
    p.tile.image = index;
    p.tile.channel = c;
    p.tile.miss_image = -1;
    p.source_w = im->width;
    p.source_h = im->height;
    p.span = 1;
    char buf[64], letter[4] = "";
    const char *meaning = channel_meaning(im, c, buf, sizeof buf);
    if (im->channels > 1)
        snprintf(letter, sizeof letter, " %c", "RGBA"[c]);
    snprintf(p.tile.label, sizeof p.tile.label, "%s%s%s%s", im->name, letter, meaning ? " " : "",
             meaning ? meaning : "");
    if (has_text(im->notes[c]))
        snprintf(p.tile.note, sizeof p.tile.note, "%s", im->notes[c]);
    return p;
}

/* The tiles of a multi-channel map's row: one per channel (at most 4), and the normal map's RGB. */
static int map_row(const mb_preview_image *im, int index, pending_tile row[5])
{
    int n = 0;
    for (int c = 0; c < im->channels && c < 4; ++c)
        row[n++] = channel_tile(im, index, c);
    if (im->role == MB_PREVIEW_NORMAL && im->channels >= 3) {
        row[n] = row[0];
        row[n].tile.kind = MB_TILE_RGB;
        row[n].tile.channel = -1;
        row[n].tile.note[0] = 0;
        snprintf(row[n].tile.label, sizeof row[n].tile.label, "%s RGB", im->name);
        ++n;
    }
    return n;
}

static int is_row_map(const mb_preview_image *im)
{
    return (im->role == MB_PREVIEW_MAP || im->role == MB_PREVIEW_NORMAL) && im->channels > 1;
}

/* The layout at box side n (mb_preview_layout without the choice of n); *too_large is set when
 * it failed only for the sheet's size. */
static mb_result layout_at(const mb_preview_layout_input *in, int n, mb_preview_sheet *sheet, int *too_large,
                           mb_error *err)
{
    mb_preview_sheet_free(sheet);
    *too_large = 0;
    if (n < MB_PREVIEW_MIN_TILE || n > MB_PREVIEW_MAX_TILE)
        return mb_error_set(err, MB_ERR_USAGE, "preview: tile size %d is outside %d..%d", n,
                            MB_PREVIEW_MIN_TILE, MB_PREVIEW_MAX_TILE);
    sheet->tile = n;
    sheet->label_size = n >= 192 ? 14 : n >= 128 ? 12 : 10;
    sheet->note_size = sheet->label_size - 2;

    int columns = 4, any_note = 0, coverage = -1, miss = -1, first_image = -1;
    for (int i = 0; i < in->image_count; ++i) {
        const mb_preview_image *im = &in->images[i];
        if (im->width <= 0 || im->height <= 0 || im->channels <= 0 || !im->name)
            return mb_error_set(err, MB_ERR_USAGE, "preview: image %d has no size", i);
        if (im->role == MB_PREVIEW_NONE)
            continue;
        if (first_image < 0)
            first_image = i;
        if (im->role == MB_PREVIEW_COVERAGE && coverage < 0)
            coverage = i;
        if (im->role == MB_PREVIEW_MISS && miss < 0)
            miss = i;
        if (is_row_map(im)) {
            pending_tile row[5];
            int count = map_row(im, i, row);
            columns = count > columns ? count : columns;
        }
        const int shown = im->role == MB_PREVIEW_MAP || im->role == MB_PREVIEW_NORMAL
                              ? (im->channels < 4 ? im->channels : 4) : 0;
        for (int c = 0; c < shown; ++c)
            any_note |= has_text(im->notes[c]);
    }
    if (first_image < 0)
        return mb_error_set(err, MB_ERR_USAGE, "preview: no image to show");
    any_note |= miss >= 0 || in->wireframe; /* the coverage tile's legend */
    sheet->width = 2 * MB_PREVIEW_MARGIN + columns * n + (columns - 1) * MB_PREVIEW_GAP;

    layout_state st = {sheet, 0, sheet->label_size + 6, MB_PREVIEW_MARGIN, err};
    if (any_note)
        st.band_h += sheet->note_size + 4;
    if (has_text(in->title)) {
        snprintf(sheet->title, sizeof sheet->title, "%s", in->title);
        sheet->title_band = (mb_preview_rect){MB_PREVIEW_MARGIN, MB_PREVIEW_MARGIN,
                                              sheet->width - 2 * MB_PREVIEW_MARGIN, MB_PREVIEW_TITLE_BAND};
        st.y += MB_PREVIEW_TITLE_BAND;
    }

    mb_result r = MB_OK;
    for (int i = 0; r == MB_OK && i < in->image_count; ++i) {
        if (!is_row_map(&in->images[i]))
            continue;
        pending_tile row[5];
        r = place_row(&st, row, map_row(&in->images[i], i, row));
    }

    /* The single tiles: coverage first, then heat maps, one-channel images and diffs in order. */
    pending_tile *flow = r == MB_OK ? malloc(((size_t)in->image_count + 1) * sizeof *flow) : NULL;
    int flow_count = 0;
    if (r == MB_OK && !flow)
        r = mb_error_set(err, MB_ERR_NOMEM, "preview: out of memory laying out %d images", in->image_count);
    if (r != MB_OK)
        return r;
    if (coverage >= 0 || miss >= 0 || in->wireframe) {
        pending_tile *p = &flow[flow_count++];
        memset(p, 0, sizeof *p);
        const mb_preview_image *ref = &in->images[coverage >= 0 ? coverage : miss >= 0 ? miss : first_image];
        p->tile.kind = MB_TILE_COVERAGE;
        p->tile.image = coverage;
        p->tile.miss_image = miss;
        p->tile.wireframe = in->wireframe != 0;
        p->source_w = ref->width;
        p->source_h = ref->height;
        p->span = 1;
        snprintf(p->tile.label, sizeof p->tile.label, "%s%s%s", coverage >= 0 ? "coverage" : "UV layout",
                 miss >= 0 ? ", misses" : "", in->wireframe && coverage >= 0 ? ", UVs" : "");
        snprintf(p->tile.note, sizeof p->tile.note, "%s%s%s", miss >= 0 ? "magenta: miss" : "",
                 miss >= 0 && in->wireframe ? "  " : "", in->wireframe ? "cyan: UVs" : "");
    }
    for (int i = 0; i < in->image_count; ++i) {
        const mb_preview_image *im = &in->images[i];
        if (im->role == MB_PREVIEW_NONE || im->role == MB_PREVIEW_COVERAGE || im->role == MB_PREVIEW_MISS ||
            is_row_map(im))
            continue;
        pending_tile *p = &flow[flow_count++];
        if (im->role == MB_PREVIEW_MAP || im->role == MB_PREVIEW_NORMAL) {
            *p = channel_tile(im, i, 0);
            continue;
        }
        memset(p, 0, sizeof *p);
        p->tile.image = i;
        p->tile.miss_image = -1;
        p->source_w = im->width;
        p->source_h = im->height;
        p->span = 1;
        if (im->role == MB_PREVIEW_HEAT) {
            p->tile.kind = MB_TILE_HEAT;
            snprintf(p->tile.label, sizeof p->tile.label, "%s%s%s 0-%.4g", im->name, im->unit ? " " : "",
                     im->unit ? im->unit : "", im->value_max);
        } else { /* MB_PREVIEW_DIFF */
            p->tile.kind = im->channels >= 3 ? MB_TILE_RGB : MB_TILE_GRAY;
            p->tile.channel = im->channels >= 3 ? -1 : 0;
            snprintf(p->tile.label, sizeof p->tile.label, "diff %s", im->name);
            long span = lround((double)im->width / im->height);
            p->span = (int)(span < 1 ? 1 : span > columns ? columns : span);
        }
    }
    for (int i = 0; r == MB_OK && i < flow_count;) {
        int used = 0, count = 0;
        while (i + count < flow_count && used + flow[i + count].span <= columns)
            used += flow[i + count++].span;
        r = place_row(&st, flow + i, count);
        i += count;
    }
    free(flow);
    if (r != MB_OK)
        return r;
    sheet->height = st.y - MB_PREVIEW_GAP + MB_PREVIEW_MARGIN;
    *too_large = sheet->width > MB_PREVIEW_MAX_SIDE || sheet->height > MB_PREVIEW_MAX_SIDE;
    if (*too_large)
        return mb_error_set(err, MB_ERR_USAGE, "preview: a %d x %d sheet of %d images is too large%s",
                            sheet->width, sheet->height, in->image_count,
                            n > MB_PREVIEW_MIN_TILE ? "; use a smaller --tile" : "");
    return MB_OK;
}

mb_result mb_preview_layout(const mb_preview_layout_input *in, mb_preview_sheet *sheet, mb_error *err)
{
    memset(sheet, 0, sizeof *sheet);
    if (!in || in->image_count < 0 || (in->image_count && !in->images))
        return mb_error_set(err, MB_ERR_USAGE, "preview: invalid image list");
    int too_large = 0;
    if (in->tile)
        return layout_at(in, in->tile, sheet, &too_large, err);
    /* Left to the layout: the default side, or a smaller one where many maps would make the sheet
     * too tall (a bake of many materials). */
    static const int sides[] = {MB_PREVIEW_DEFAULT_TILE, 192, 128, 96, MB_PREVIEW_MIN_TILE};
    mb_result r = MB_OK;
    for (size_t i = 0; i < sizeof sides / sizeof *sides; ++i) {
        if ((r = layout_at(in, sides[i], sheet, &too_large, err)) == MB_OK || !too_large)
            break;
    }
    return r;
}

void mb_preview_sheet_free(mb_preview_sheet *sheet)
{
    free(sheet->tiles);
    memset(sheet, 0, sizeof *sheet);
}

/* ---------------------------------------------------------------- drawing */

static const float kBackground[3] = {0.13f, 0.13f, 0.13f};
static const float kLabelColour[3] = {0.93f, 0.93f, 0.93f};
static const float kNoteColour[3] = {0.62f, 0.62f, 0.62f};
static const float kWireColour[4] = {0.0f, 0.9f, 0.9f, 0.55f}; /* over the grey, under the misses */
static const float kMissColour[3] = {1.0f, 0.0f, 1.0f};
static const float kCoveredGrey = 0.5f;
static const char kHeatMap[] = "inferno";

/* 1 when both paths name one existing file. */
static int same_file(const char *a, const char *b)
{
    struct stat sa, sb;
    return stat(a, &sa) == 0 && stat(b, &sb) == 0 && sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

/* The low poly's UV edges, 3 per triangle, shifted into [0, 1] as the bake's wrap rule does. */
static mb_result wireframe_segments(const mb_mesh *low, mb_uv_wrap wrap, float **out, size_t *count,
                                    mb_error *err)
{
    *out = NULL;
    *count = 0;
    if (!low->uvs || !low->triangle_count)
        return MB_OK;
    float *seg = malloc(low->triangle_count * 12 * sizeof *seg);
    if (!seg)
        return mb_error_set(err, MB_ERR_NOMEM, "preview: out of memory for %zu UV edges",
                            3 * low->triangle_count);
    size_t n = 0;
    for (size_t t = 0; t < low->triangle_count; ++t) {
        const float *uv = low->uvs + 6 * t;
        int finite = 1;
        for (int k = 0; k < 6; ++k)
            finite &= isfinite(uv[k]) != 0;
        if (!finite)
            continue;
        double tile[2] = {0.0, 0.0};
        if (wrap == MB_UV_WRAP_REPEAT)
            mb_raster_uv_tile(uv, tile);
        for (int e = 0; e < 3; ++e) {
            const float *a = uv + 2 * e, *b = uv + 2 * ((e + 1) % 3);
            float *s = seg + 4 * n++;
            s[0] = (float)(a[0] - tile[0]);
            s[1] = (float)(a[1] - tile[1]);
            s[2] = (float)(b[0] - tile[0]);
            s[3] = (float)(b[1] - tile[1]);
        }
    }
    *out = seg;
    *count = n;
    return MB_OK;
}

/* Everything mb_preview_write holds, released in one place. */
typedef struct preview_state {
    int count, capacity;       /* images added; entries allocated in each array below */
    mb_preview_image *images;
    const char **paths;
    const mb_preview_plane **planes; /* in memory, else NULL: read paths */
    mb_image *full;            /* heat maps, read whole for their maximum */
    mb_image *fitted;          /* each image at its picture size */
    mb_mesh loaded;
    float *segments;
    size_t segment_count;
    mb_image canvas;
    mb_preview_sheet sheet;
} preview_state;

/* Room for capacity images in every array of s (zeroed); MB_ERR_NOMEM naming out_path. */
static mb_result preview_state_alloc(preview_state *s, int capacity, const char *out_path, mb_error *err)
{
    const size_t n = capacity > 0 ? (size_t)capacity : 1;
    s->capacity = capacity;
    s->images = calloc(n, sizeof *s->images);
    s->paths = calloc(n, sizeof *s->paths);
    s->planes = calloc(n, sizeof *s->planes);
    s->full = calloc(n, sizeof *s->full);
    s->fitted = calloc(n, sizeof *s->fitted);
    if (!s->images || !s->paths || !s->planes || !s->full || !s->fitted)
        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for %d images", out_path, capacity);
    return MB_OK;
}

static void preview_state_free(preview_state *s)
{
    for (int i = 0; i < s->count; ++i) {
        mb_image_free(&s->full[i]);
        mb_image_free(&s->fitted[i]);
    }
    free(s->images);
    free(s->paths);
    free(s->planes);
    free(s->full);
    free(s->fitted);
    mb_preview_sheet_free(&s->sheet);
    mb_mesh_free(&s->loaded);
    free(s->segments);
    mb_image_free(&s->canvas);
}

/* The largest finite value of a heat map (the colour map's top), 1 when none is above 0. */
static float plane_max(const float *values, size_t n)
{
    float top = 0.0f;
    for (size_t i = 0; i < n; ++i)
        if (isfinite(values[i]) && values[i] > top)
            top = values[i];
    return top > 0.0f ? top : 1.0f;
}

/* A plane in memory at a picture's size, box-filtered (as coverage, misses and heat maps from
 * files are); a byte mask is widened to floats for the filter and the copy released. */
static mb_result fitted_plane(const mb_preview_plane *p, const mb_preview_rect *pic, mb_image *out, mb_error *err)
{
    mb_image src = {p->width, p->height, 1, (float *)p->values};
    const size_t n = (size_t)p->width * (size_t)p->height;
    if (!p->values) {
        if (!(src.pixels = malloc(n * sizeof *src.pixels)))
            return mb_error_set(err, MB_ERR_NOMEM, "preview: out of memory for a %d x %d plane", p->width,
                                p->height);
        for (size_t i = 0; i < n; ++i)
            src.pixels[i] = (float)p->mask[i];
    }
    mb_result r = mb_image_resample(&src, pic->width, pic->height, MB_RESAMPLE_BOX, out, err);
    if (!p->values)
        free(src.pixels);
    return r;
}

/* Adds one file (or in-memory plane) to the state; skips non-images and the sheet itself. */
static mb_result add_image(preview_state *s, const char *path, const mb_preview_plane *plane, int is_diff,
                           const char *layout_name, const char *const *notes, const char *out_path, mb_error *err)
{
    const mb_layout *layout = NULL;
    const char *unit = NULL;
    mb_preview_role role = mb_preview_role_of(path, &layout, &unit);
    if (is_diff)
        role = MB_PREVIEW_DIFF;
    if (role == MB_PREVIEW_NONE || (!plane && same_file(path, out_path)))
        return MB_OK;
    if (s->count == s->capacity)
        return mb_error_set(err, MB_ERR_USAGE, "%s: more images than the sheet was given", path);
    if (role == MB_PREVIEW_MAP && layout_name)
        layout = mb_layout_find(layout_name); /* a custom layout has no meanings to show */
    mb_preview_image *im = &s->images[s->count];
    memset(im, 0, sizeof *im);
    im->name = base_name(path);
    im->role = role;
    im->layout = role == MB_PREVIEW_MAP ? layout : NULL;
    im->unit = unit;
    for (int c = 0; c < 4 && notes; ++c)
        im->notes[c] = notes[c];
    s->paths[s->count] = path;
    s->planes[s->count] = plane;
    if (plane) {
        if (plane->width <= 0 || plane->height <= 0 || (!plane->values && !plane->mask))
            return mb_error_set(err, MB_ERR_USAGE, "%s: an empty plane for the preview sheet", path);
        im->width = plane->width;
        im->height = plane->height;
        im->channels = 1;
        if (role == MB_PREVIEW_HEAT)
            im->value_max = plane->values ? plane_max(plane->values, (size_t)plane->width * (size_t)plane->height)
                                          : 1.0f;
        ++s->count;
        return MB_OK;
    }
    mb_result r = mb_image_info(path, &im->width, &im->height, &im->channels, NULL, err);
    if (r != MB_OK)
        return r;
    if (role == MB_PREVIEW_HEAT) {
        mb_image *full = &s->full[s->count];
        if ((r = mb_image_read_channels(path, 0, 1, full, err)) != MB_OK)
            return r;
        im->value_max = plane_max(full->pixels, (size_t)full->width * (size_t)full->height);
    }
    ++s->count;
    return MB_OK;
}

/* Image i at the size of its picture on the sheet (read once; tiles of one image share it). */
static mb_result fitted_image(preview_state *s, int i, const mb_preview_rect *pic, const mb_image **out,
                              mb_error *err)
{
    mb_image *f = &s->fitted[i];
    if (!f->pixels || f->width != pic->width || f->height != pic->height) {
        mb_image_free(f);
        const mb_preview_role role = s->images[i].role;
        mb_result r;
        if (s->planes[i])
            r = fitted_plane(s->planes[i], pic, f, err);
        else if (role == MB_PREVIEW_HEAT)
            r = mb_image_resample(&s->full[i], pic->width, pic->height, MB_RESAMPLE_BOX, f, err);
        else
            r = mb_image_read_fit(s->paths[i], pic->width, pic->height,
                                  role == MB_PREVIEW_COVERAGE || role == MB_PREVIEW_MISS ? MB_RESAMPLE_BOX
                                                                                         : MB_RESAMPLE_SHARP,
                                  f, err);
        if (r != MB_OK)
            return r;
    }
    *out = f;
    return MB_OK;
}

static mb_result draw_coverage(preview_state *s, const mb_preview_tile *t, mb_error *err)
{
    const mb_preview_rect *p = &t->picture;
    const mb_image *im = NULL;
    mb_result r;
    if (t->image >= 0) {
        if ((r = fitted_image(s, t->image, p, &im, err)) != MB_OK ||
            (r = mb_canvas_paste(&s->canvas, p->x, p->y, im, 0, kCoveredGrey, err)) != MB_OK)
            return r;
    } else {
        float *black = calloc((size_t)p->width * (size_t)p->height, sizeof *black);
        if (!black)
            return mb_error_set(err, MB_ERR_NOMEM, "preview: out of memory");
        mb_image zero = {p->width, p->height, 1, black};
        r = mb_canvas_paste(&s->canvas, p->x, p->y, &zero, 0, 1.0f, err);
        free(black);
        if (r != MB_OK)
            return r;
    }
    if (t->wireframe && (r = mb_canvas_lines(&s->canvas, p->x, p->y, p->width, p->height, s->segments,
                                             s->segment_count, kWireColour, err)) != MB_OK)
        return r;
    if (t->miss_image >= 0 && ((r = fitted_image(s, t->miss_image, p, &im, err)) != MB_OK ||
                               (r = mb_canvas_mark(&s->canvas, p->x, p->y, im, kMissColour, err)) != MB_OK))
        return r;
    return MB_OK;
}

static mb_result draw_tile(preview_state *s, const mb_preview_tile *t, mb_error *err)
{
    const mb_preview_sheet *sh = &s->sheet;
    const mb_preview_rect *b = &t->label_band, *p = &t->picture;
    mb_result r = mb_canvas_text(&s->canvas, b->x, b->y + sh->label_size, sh->label_size, t->label, kLabelColour,
                                 b->x, b->y, b->width, b->height, err);
    if (r == MB_OK && t->note[0])
        r = mb_canvas_text(&s->canvas, b->x, b->y + sh->label_size + 4 + sh->note_size, sh->note_size, t->note,
                           kNoteColour, b->x, b->y, b->width, b->height, err);
    if (r != MB_OK)
        return r;
    if (t->kind == MB_TILE_COVERAGE)
        return draw_coverage(s, t, err);
    const mb_image *im;
    if ((r = fitted_image(s, t->image, p, &im, err)) != MB_OK)
        return r;
    if (t->kind == MB_TILE_HEAT)
        return mb_canvas_heat(&s->canvas, p->x, p->y, im, s->images[t->image].value_max, kHeatMap, err);
    return mb_canvas_paste(&s->canvas, p->x, p->y, im, t->kind == MB_TILE_RGB ? -1 : t->channel, 1.0f, err);
}

static mb_result preview_run(preview_state *s, const char *out_path, const char *const *images,
                             int image_count, const mb_preview_options *opts, mb_error *err)
{
    mb_result r = MB_OK;
    for (int i = 0; r == MB_OK && i < image_count; ++i)
        if (images[i])
            r = add_image(s, images[i], NULL, 0, opts->layouts ? opts->layouts[i] : NULL,
                          opts->notes ? opts->notes + 4 * i : NULL, out_path, err);
    for (int i = 0; r == MB_OK && opts->planes && i < opts->plane_count; ++i)
        r = add_image(s, opts->planes[i].name, &opts->planes[i], 0, NULL, NULL, out_path, err);
    for (int i = 0; r == MB_OK && i < opts->diff_count; ++i)
        if (opts->diffs && opts->diffs[i])
            r = add_image(s, opts->diffs[i], NULL, 1, NULL, NULL, out_path, err);
    if (r != MB_OK)
        return r;
    if (!s->count)
        return mb_error_set(err, MB_ERR_INPUT, "%s: none of the %d files given is an image to preview",
                            out_path, image_count + opts->diff_count);

    const mb_mesh *low = opts->low_mesh;
    if (!low && opts->low_path) {
        const mb_load_options lo = {.require_uvs = 1};
        if ((r = mb_mesh_load(opts->low_path, &lo, &s->loaded, err)) != MB_OK)
            return r;
        low = &s->loaded;
    }
    if (low && (r = wireframe_segments(low, opts->uv_wrap, &s->segments, &s->segment_count, err)) != MB_OK)
        return r;

    const mb_preview_layout_input in = {s->images, s->count, s->segment_count > 0, opts->tile, opts->title};
    if ((r = mb_preview_layout(&in, &s->sheet, err)) != MB_OK ||
        (r = mb_canvas_create(&s->canvas, s->sheet.width, s->sheet.height, kBackground, err)) != MB_OK)
        return r;
    const mb_preview_rect *tb = &s->sheet.title_band;
    if (s->sheet.title[0] &&
        (r = mb_canvas_text(&s->canvas, tb->x, tb->y + MB_PREVIEW_TITLE_SIZE + 2, MB_PREVIEW_TITLE_SIZE,
                            s->sheet.title, kLabelColour, tb->x, tb->y, tb->width, tb->height, err)) != MB_OK)
        return r;
    for (int i = 0; r == MB_OK && i < s->sheet.tile_count; ++i)
        r = draw_tile(s, &s->sheet.tiles[i], err);
    if (r != MB_OK)
        return r;
    /* Full-size pictures are no longer needed while the sheet is written. */
    for (int i = 0; i < s->count; ++i)
        mb_image_free(&s->full[i]);
    return mb_canvas_write(out_path, &s->canvas, err);
}

mb_result mb_preview_write(const char *out_path, const char *const *images, int image_count,
                           const mb_preview_options *opts, mb_preview_sheet *sheet, mb_error *err)
{
    static const mb_preview_options defaults;
    if (!opts)
        opts = &defaults;
    if (!out_path || !*out_path)
        return mb_error_set(err, MB_ERR_USAGE, "preview: no output path");
    if (image_count < 0 || (image_count && !images) || opts->diff_count < 0 || opts->plane_count < 0)
        return mb_error_set(err, MB_ERR_USAGE, "%s: invalid image list", out_path);
    preview_state *s = calloc(1, sizeof *s);
    if (!s)
        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory", out_path);
    mb_result r = preview_state_alloc(s, image_count + opts->plane_count + opts->diff_count, out_path, err);
    if (r == MB_OK)
        r = preview_run(s, out_path, images, image_count, opts, err);
    if (sheet) {
        *sheet = s->sheet; /* the tiles go to the caller */
        memset(&s->sheet, 0, sizeof s->sheet);
    }
    preview_state_free(s);
    free(s);
    return r;
}
