/* maskbake/preview.h - the preview sheet of a bake's output folder: every channel of every baked map as
 * a labelled grey tile, the normal map in colour, coverage with the ray misses in magenta over
 * the low poly's UV wireframe, heat maps of adaptive sampling, compare difference images.
 *
 * Two halves. mb_preview_layout computes the sheet as data (tile rectangles, labels, what each
 * tile shows) from image sizes alone, without OpenImageIO, so the layout is unit-tested exactly.
 * mb_preview_write reads the images, lays them out and draws them through the canvas
 * functions of the OpenImageIO module (ImageBufAlgo resize, paste, render_text, render_line).
 *
 * Geometry, in sheet pixels (tile = the options' tile side, N):
 * - an outer margin of MB_PREVIEW_MARGIN, a gap of MB_PREVIEW_GAP between tiles and rows;
 * - a title band of MB_PREVIEW_TITLE_BAND on top when a title is given;
 * - each tile's picture fits an N x N box (aspect kept, the long side N), under a label band:
 *   one line (label_size + 6 px), or two when any tile of the sheet has a note
 *   (+ note_size + 4 px); the picture sits at the box's top-left;
 * - one row per multi-channel map (its channels in order R G B A, the normal map's RGB tile
 *   last), in input order; then every single-tile item (the coverage tile, heat maps, one-channel
 *   images, difference images) flows left to right into rows of `columns` boxes, where columns is
 *   the longest map row (at least 4). A difference image wider than tall spans round(aspect)
 *   boxes (at most columns) and fits their joint width;
 * - a row is as tall as its tallest picture; the sheet is 2 margins + columns boxes + gaps wide.
 */
#ifndef MASKBAKE_PREVIEW_H
#define MASKBAKE_PREVIEW_H

#include "maskbake.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MB_PREVIEW_MARGIN 8
#define MB_PREVIEW_GAP 8
#define MB_PREVIEW_TITLE_BAND 26
#define MB_PREVIEW_TITLE_SIZE 16
#define MB_PREVIEW_DEFAULT_TILE 256
#define MB_PREVIEW_MIN_TILE 64
#define MB_PREVIEW_MAX_TILE 2048
#define MB_PREVIEW_MAX_SIDE 32768 /* a sheet's width and height at most */
#define MB_PREVIEW_TEXT 128

/* What a file is to the sheet, from its name (mb_preview_role_of). */
typedef enum mb_preview_role {
    MB_PREVIEW_NONE = 0,     /* not shown: not an image, or the sheet itself */
    MB_PREVIEW_MAP,          /* a packed map or any other image: a grey tile per channel */
    MB_PREVIEW_NORMAL,       /* tangent-space normal map: grey per channel, then an RGB tile */
    MB_PREVIEW_COVERAGE,     /* coverage.exr: 1 where a low-poly triangle covers the texel */
    MB_PREVIEW_MISS,         /* miss.exr: 1 where covered but the projection missed */
    MB_PREVIEW_HEAT,         /* ao_rays.exr, ao_error.exr: through a colour map, 0 .. its maximum */
    MB_PREVIEW_DIFF          /* a `maskbake compare --diff` image (never from a name) */
} mb_preview_role;

/* The role of a file name (the final path component is used), and for MB_PREVIEW_MAP the
 * built-in layout its stem implies (mask -> hdrp-mask, orm -> gltf-orm, detail -> hdrp-detail;
 * NULL otherwise) and for MB_PREVIEW_HEAT a short unit ("rays/texel", "AO error"). Stems are
 * matched with any image extension (.png .exr .tif .tiff .tga); other extensions and the stem
 * "preview" are MB_PREVIEW_NONE. layout and unit may be NULL. */
mb_preview_role mb_preview_role_of(const char *name, const mb_layout **layout, const char **unit);

/* One image the layout is given: its sizes from the file header. */
typedef struct mb_preview_image {
    const char *name;            /* file name shown in labels, e.g. "mask.png" */
    mb_preview_role role;
    const mb_layout *layout;     /* MB_PREVIEW_MAP: channel meanings, or NULL (no meanings) */
    const char *unit;            /* MB_PREVIEW_HEAT: shown in the label, or NULL */
    float value_max;             /* MB_PREVIEW_HEAT: the value drawn brightest (shown) */
    int width, height, channels;
    const char *notes[4];        /* per channel, or NULL: what it was baked from, a second line */
} mb_preview_image;

typedef struct mb_preview_layout_input {
    const mb_preview_image *images;
    int image_count;             /* any number */
    int wireframe;               /* nonzero: a UV wireframe exists (the coverage tile shows it) */
    int tile;                    /* box side N; 0 -> MB_PREVIEW_DEFAULT_TILE, or the largest of
                                    192, 128, 96 and 64 whose sheet fits MB_PREVIEW_MAX_SIDE */
    const char *title;           /* NULL or "": no title band */
} mb_preview_layout_input;

typedef enum mb_preview_tile_kind {
    MB_TILE_GRAY,      /* channel `channel` of image `image` as grey */
    MB_TILE_RGB,       /* channels 0..2 of image `image` as colour */
    MB_TILE_COVERAGE,  /* image (coverage, or -1) grey, the wireframe, miss_image in magenta */
    MB_TILE_HEAT       /* channel 0 of image through a colour map, value_max brightest */
} mb_preview_tile_kind;

typedef struct mb_preview_rect {
    int x, y, width, height;
} mb_preview_rect;

typedef struct mb_preview_tile {
    mb_preview_tile_kind kind;
    int image;                   /* index into the input images, or -1 (coverage tile only) */
    int channel;                 /* MB_TILE_GRAY */
    int miss_image;              /* MB_TILE_COVERAGE: miss.exr's index, or -1 */
    int wireframe;               /* MB_TILE_COVERAGE: draw the UV wireframe */
    mb_preview_rect picture;     /* where the image is drawn */
    mb_preview_rect label_band;  /* above the picture, as wide as its box; text is clipped to it */
    char label[MB_PREVIEW_TEXT]; /* e.g. "mask.png G ao" */
    char note[MB_PREVIEW_TEXT];  /* second line, or "" */
} mb_preview_tile;

typedef struct mb_preview_sheet {
    int width, height;
    int tile;                    /* N as resolved */
    int label_size, note_size;   /* font sizes in pixels */
    mb_preview_rect title_band;  /* zero size without a title */
    char title[MB_PREVIEW_TEXT];
    int tile_count;
    mb_preview_tile *tiles;      /* tile_count tiles, owned: mb_preview_sheet_free */
} mb_preview_sheet;

/* Lays the sheet out (the rules at the top of this file) into *sheet, whose tiles it allocates
 * (release them with mb_preview_sheet_free, also after a failure). Pure: reads only its input.
 * An input with nothing to show, a tile side outside [MB_PREVIEW_MIN_TILE, MB_PREVIEW_MAX_TILE]
 * or a sheet over MB_PREVIEW_MAX_SIDE pixels at that side (at 64 when the side was left to the
 * layout) is MB_ERR_USAGE. */
mb_result mb_preview_layout(const mb_preview_layout_input *in, mb_preview_sheet *sheet, mb_error *err);

/* Releases a sheet's tiles and zeroes it. Safe on a zeroed sheet. */
void mb_preview_sheet_free(mb_preview_sheet *sheet);

/* The size of a width x height picture fitted into a box_w x box_h box, aspect kept (each side
 * at least 1). */
void mb_preview_fit(int width, int height, int box_w, int box_h, int *out_w, int *out_h);

/* A plane held in memory, shown as the file `name` would be: a bake draws its coverage, misses
 * and rays per texel from its result when no EXR of them is written. */
typedef struct mb_preview_plane {
    const char *name;            /* "coverage.exr", "miss.exr", "ao_rays.exr", ...: gives the role */
    int width, height;
    const float *values;         /* width * height values, or NULL ... */
    const uint8_t *mask;         /* ... width * height bytes (0 or 1) */
} mb_preview_plane;

typedef struct mb_preview_options {
    int tile;                    /* box side; 0 -> MB_PREVIEW_DEFAULT_TILE */
    const char *title;           /* first line of the sheet, or NULL */
    const mb_mesh *low_mesh;     /* the low poly whose UV triangles are drawn, or NULL ... */
    const char *low_path;        /* ... else loaded from here (mb_mesh_load), or NULL: no wireframe */
    mb_uv_wrap uv_wrap;          /* the bake's rule, so the wireframe lands where texels did */
    const char *const *layouts;  /* image_count built-in layout names (NULL entries: from the
                                    file name), or NULL */
    const char *const *notes;    /* image_count * 4 channel notes (NULL entries: none), or NULL */
    const char *const *diffs;    /* compare difference images added as tiles */
    int diff_count;
    const mb_preview_plane *planes; /* shown after the images, before the diffs; borrowed */
    int plane_count;
} mb_preview_options;

/* Reads the images (paths; the role of each from its file name: non-images, such as
 * model.gltf and report.json, and out_path itself are skipped), lays them out and writes the
 * sheet to out_path (8-bit RGB, atomically, tagged as a maskbake preview sheet; see
 * mb_image_is_preview_sheet). The maps are downsampled with lanczos3 (enlarged with a box
 * filter, so texels stay square), clamped to [0, 1]; a miss anywhere under a sheet pixel marks
 * it magenta. sheet (may be NULL) receives the layout drawn (the caller releases it with
 * mb_preview_sheet_free, also after a failure). Unreadable images are MB_ERR_INPUT
 * naming the file; MB_ERR_OUTPUT when the sheet cannot be written. */
mb_result mb_preview_write(const char *out_path, const char *const *images, int image_count,
                           const mb_preview_options *opts, mb_preview_sheet *sheet, mb_error *err);

#ifdef __cplusplus
}
#endif

#endif /* MASKBAKE_PREVIEW_H */
