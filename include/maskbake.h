/* maskbake.h - the whole public API of libmaskbake.
 *
 * Conventions (hold for every function below):
 * - Option structs are zero-initialisable: a zero field means "the documented default".
 * - Every fallible call returns an mb_result and, when err is not NULL, fills err->message
 *   with one line naming the file (if any) and the problem. The caller owns all memory;
 *   a struct filled by a call is released with its matching *_free function.
 * - No hidden global state: nothing here keeps data between calls, except one documented
 *   once-per-process state: the first image call (mb_image_*, mb_layout_write, ...) loads the
 *   OpenImageIO module libmaskbake-oiio.so, found relative to the library's own file (or
 *   $MASKBAKE_OIIO_MODULE). A loaded module stays loaded; a failed load is not kept, so the next
 *   image call tries again.
 * - libmaskbake.so exports exactly the functions declared here (its version script is made from
 *   this file). python/maskbake/_capi.py mirrors the structs field for field: a struct changed
 *   here is changed there too (tests/python_bindings.sh compares every offset and size).
 * - Units: positions and distances are scene units (whatever the mesh file uses);
 *   UVs use glTF's convention: origin at the image's top-left, v grows downward.
 *   Texel (i, j) covers [i, i+1) x [j, j+1) in pixel space; its centre is ((i+.5)/W, (j+.5)/H).
 */
#ifndef MASKBAKE_H
#define MASKBAKE_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

#define MB_VERSION_STRING "0.1.0"

/* ---------------------------------------------------------------- results and errors */

/* One result enum. Values 0..4 equal the CLI exit codes. */
typedef enum mb_result {
    MB_OK = 0,
    MB_ERR_FAILED = 1,   /* the work ran and failed (a comparison differed, a library call failed) */
    MB_ERR_USAGE = 2,    /* invalid options or arguments */
    MB_ERR_INPUT = 3,    /* invalid or unreadable input */
    MB_ERR_OUTPUT = 4,   /* output could not be written */
    MB_ERR_NOMEM = 5     /* out of memory (exit code 1) */
} mb_result;

typedef struct mb_error {
    char message[1024];  /* one line, no trailing newline; empty when no error */
} mb_error;

/* Sets err->message (printf-style, truncated to fit) when err is not NULL; returns code. */
mb_result mb_error_set(mb_error *err, mb_result code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Exit code a command should return for a result (MB_ERR_NOMEM -> 1). */
int mb_result_exit_code(mb_result r);

/* Short constant name of a result, e.g. "invalid input". */
const char *mb_result_string(mb_result r);

/* ---------------------------------------------------------------- mesh model (mesh/) */

/* A material's texture slots, in glTF's terms. */
typedef enum mb_texture_slot {
    MB_TEXTURE_NONE = 0,
    MB_TEXTURE_BASE_COLOR,
    MB_TEXTURE_METALLIC_ROUGHNESS,
    MB_TEXTURE_NORMAL,
    MB_TEXTURE_OCCLUSION,
    MB_TEXTURE_EMISSIVE
} mb_texture_slot;

/* glTF's property name of a slot ("baseColorTexture", "metallicRoughnessTexture",
 * "normalTexture", "occlusionTexture", "emissiveTexture"), or "none". */
const char *mb_texture_slot_name(mb_texture_slot slot);

/* How a texture lookup treats UVs outside [0, 1] (glTF's sampler wrapS / wrapT). */
typedef enum mb_texture_wrap {
    MB_WRAP_REPEAT = 0, /* glTF's default (10497) */
    MB_WRAP_CLAMP,      /* CLAMP_TO_EDGE (33071); an OBJ map's -clamp on */
    MB_WRAP_MIRROR      /* MIRRORED_REPEAT (33648) */
} mb_texture_wrap;

/* The UV sets a mesh keeps for its materials' textures (mb_mesh.texcoords): TEXCOORD_0 and _1. */
#define MB_TEXCOORD_SETS 2

/* One image a material factor is multiplied by at the hit (a glTF textureInfo, an OBJ map_*).
 * The value read is channel `channel` (base colour: channels 0..2) of the image, box-filtered
 * over the sample's footprint, sRGB-decoded to linear first when srgb is set. */
typedef struct mb_texture_ref {
    int file;            /* 0: no texture; else mb_mesh.texture_files[file - 1] */
    int channel;         /* first channel read: glTF roughness 1 (G), metallic 2 (B); OBJ 0 */
    int texcoord;        /* the UV set it samples: mb_mesh.texcoords[texcoord] */
    int srgb;            /* nonzero: the image holds sRGB-encoded colour (base colour) */
    mb_texture_wrap wrap_s, wrap_t;
    int has_transform;   /* nonzero: transform holds KHR_texture_transform (an OBJ map's -o/-s) */
    float transform[6];  /* u' = t[0] u + t[1] v + t[2], v' = t[3] u + t[4] v + t[5] */
    int unit_vectors;    /* nonzero: each texel's RGB is a unit vector stored v * 0.5 + 0.5 (a normal
                            map), made unit again in float before MIP-mapping, so a filtered value's
                            length is the spread of the vectors it averages, not the 8-bit rounding */
} mb_texture_ref;

typedef struct mb_material {
    char name[64];
    float base_color[4]; /* linear RGBA, default (1,1,1,1) */
    float metallic;      /* [0, 1], default 1 as in glTF (OBJ: 0 without the PBR extension's Pm) */
    float roughness;     /* perceptual roughness [0, 1], default 1 as in glTF */
    /* The texture whose UV mapping the loaded UVs follow (glTF: baseColorTexture, else the
     * first of metallicRoughness, normal, occlusion, emissive), the UV set it samples, and its
     * KHR_texture_transform as u' = t[0] u + t[1] v + t[2], v' = t[3] u + t[4] v + t[5]
     * (identity when it has none). uv_transform_applied: that map was applied to this
     * material's triangles' UVs, which happens when uv_texture_set is the UV set loaded. All
     * zero for formats without textures. */
    mb_texture_slot uv_texture;
    int uv_texture_set;
    int uv_transform_applied;
    float uv_transform[6];
    /* The textures the factors above are multiplied by, as glTF defines (factor x texture):
     * glTF baseColorTexture and metallicRoughnessTexture (G roughness, B metallic), OBJ map_Kd,
     * map_Pr and map_Pm. file 0 where there is none. */
    mb_texture_ref base_color_texture, roughness_texture, metallic_texture;
    /* The tangent-space normal map that perturbs the shading normal (glTF normalTexture, RGB
     * linear, +Y up; OBJ norm), in the MikkTSpace frame of its UV set; file 0 where there is
     * none. normal_scale multiplies its X and Y (glTF's scale, OBJ's -bm; 1 when not given). */
    mb_texture_ref normal_texture;
    float normal_scale;
    /* The occlusion the material's texture bakes in (glTF occlusionTexture: R, linear), read as
     * glTF defines it: 1 + strength (R - 1), so strength 0 is no occlusion; file 0 where there is
     * none (occlusion 1). occlusion_strength is glTF's strength (1 when not given). */
    mb_texture_ref occlusion_texture;
    float occlusion_strength;
} mb_material;

/* A named part of a mesh, as the file names it (bake groups match low and high parts by name):
 * an OBJ's `o` or `g` statement, a glTF node's name (its mesh's when the node has none). "" is
 * a part without a name (OBJ faces before the first `o`/`g`, a glTF node and mesh without one). */
typedef struct mb_part {
    char name[128];
} mb_part;

/* A triangle mesh as structure of arrays. Optional arrays are NULL when absent. */
typedef struct mb_mesh {
    size_t vertex_count;
    double *positions;      /* 3 * vertex_count */
    float *normals;         /* 3 * vertex_count, unit length, or NULL */
    float *face_normals;    /* 3 * triangle_count: one shading normal a triangle, as a flat-shaded
                               file gives it (mb_load_options.flat_shading), or NULL; normals is
                               NULL when it is set */
    float *colors;          /* 4 * vertex_count, linear RGBA in [0, 1], or NULL */

    size_t triangle_count;
    uint32_t *indices;      /* 3 * triangle_count, counter-clockwise = front */
    float *uvs;             /* 6 * triangle_count: the loaded UV set (mb_load_options.uv_set, default 0)
                               per corner (u0 v0 u1 v1 u2 v2), or NULL */
    uint32_t *triangle_materials; /* triangle_count indices into materials, or NULL */

    size_t material_count;
    mb_material *materials; /* material_count entries, or NULL */

    /* Facts the loader learned (not errors). */
    size_t polygons_split;     /* polygons with more than 3 corners that were triangulated */

    /* The image files the materials' textures read (mb_texture_ref.file), resolved against the
     * mesh file's folder as its references are listed; texture_file_count entries, or NULL. */
    size_t texture_file_count;
    char **texture_files;
    /* For images embedded in the mesh file (a glTF bufferView, as a GLB holds its images, or a
     * base64 data: URI):
     * their encoded bytes (PNG or JPEG) and sizes, texture_files naming them "FILE#imageN.png";
     * NULL entries for images in files of their own. Both NULL when no image is embedded. */
    unsigned char **texture_file_bytes;
    size_t *texture_file_sizes;
    /* Per-corner UVs (6 * triangle_count) of the UV sets the textures sample, as the file
     * holds them (no texture transform; OBJ, PLY v flipped as mesh->uvs), loaded only with
     * mb_load_options.texture_uvs; NULL otherwise and for sets no texture samples. */
    float *texcoords[MB_TEXCOORD_SETS];
    uint32_t *triangle_parts;  /* triangle_count indices into parts, or NULL when the file names no
                                  part (no OBJ `o`/`g`, no glTF node or mesh name; PLY, OFF, STL) */
    size_t part_count;
    mb_part *parts;            /* part_count entries in order of first use, or NULL */
} mb_mesh;

/* A loader's warning about a file it still read as the file says (a glTF accessor whose type
 * its attribute may not have, POSITION without min/max, ...): message is one line, no newline,
 * that names the file and the rule broken. Called from the loading thread, once a warning. */
typedef void (*mb_load_warning_fn)(void *user, const char *message);

typedef struct mb_load_options {
    int require_uvs;    /* nonzero: a mesh without the UV set below is MB_ERR_INPUT */
    int uv_set;         /* which UV set becomes mesh->uvs: glTF TEXCOORD_<uv_set>; 0 = TEXCOORD_0.
                           A set no primitive has is MB_ERR_INPUT naming it; OBJ, PLY, OFF and
                           STL hold at most set 0. */
    int threads;        /* threads an OBJ is parsed with; 0 -> OpenMP's default. The mesh is the
                           same for any count. */
    int flat_shading;   /* nonzero: an OBJ whose every face carries one normal on all its corners
                           (a flat-shaded export) loads with those as face_normals and its own
                           vertices, instead of a vertex for every corner (3 a triangle): for a
                           high poly, whose shading normals are all the bake reads of them */
    int skip_uvs;       /* nonzero (and require_uvs zero): mesh->uvs is NULL, for a high poly, whose
                           atlas the bake never reads. An OBJ's vt lines are then passed over, not
                           parsed or checked, and its 24 bytes a triangle of corner UVs never
                           built; other formats read them and drop them */
    int texture_uvs;    /* nonzero: mesh->texcoords holds every UV set a material's texture
                           samples (a high poly whose textures a bake reads; skip_uvs still drops
                           mesh->uvs). A textured primitive without its set is MB_ERR_INPUT */
    mb_load_warning_fn warning; /* called once for each warning, or NULL: warnings are not said */
    void *warning_user;         /* handed to warning */
} mb_load_options;

/* Loads OBJ, PLY, OFF, STL (maskbake's own readers, mesh/load_*.c) or glTF/GLB (tinygltf),
 * chosen by extension. The path must name a regular, non-empty file or a part folder: FIFOs,
 * devices and empty files are MB_ERR_INPUT, checked before the file is opened (a FIFO never
 * blocks a load). A folder loads its mesh files (by name, in byte order) as the parts of one
 * mesh, a file without part names as one part named by its file name without the extension; a
 * symbolic link, a folder or a file of another kind inside it, or no mesh file, is MB_ERR_INPUT
 * naming it. Validates: no triangles, NaN/Inf positions or UVs, indices out of range are
 * MB_ERR_INPUT, with the file (and for text formats the line) in the message.
 * UVs of bottom-left-origin formats (OBJ, PLY, OFF) are flipped to glTF's convention. OBJ
 * vertices are split where their corners carry different normals (hard edges); OBJ materials
 * (usemtl + mtllib) become materials and triangle_materials. On failure *out is left zeroed. */
mb_result mb_mesh_load(const char *path, const mb_load_options *opts, mb_mesh *out, mb_error *err);

/* The mesh file formats. */
typedef enum mb_mesh_format {
    MB_MESH_FORMAT_UNKNOWN = 0,
    MB_MESH_FORMAT_OBJ,
    MB_MESH_FORMAT_PLY,
    MB_MESH_FORMAT_OFF,
    MB_MESH_FORMAT_STL,
    MB_MESH_FORMAT_GLTF,
    MB_MESH_FORMAT_GLB
} mb_mesh_format;

/* The format mb_mesh_load reads path as, from its extension compared case-insensitively
 * ("MESH.OBJ" is OBJ); MB_MESH_FORMAT_UNKNOWN for any other. */
mb_mesh_format mb_mesh_format_from_path(const char *path);

/* Writes OBJ, PLY (binary) or OFF through OpenMesh, or glTF/GLB through tinygltf, by extension;
 * per-corner UVs, normals and colours where the format holds them. Written to a temporary name
 * and renamed when complete. */
mb_result mb_mesh_save(const char *path, const mb_mesh *mesh, mb_error *err);

/* Releases every array and zeroes the struct. Safe on a zeroed mesh. */
void mb_mesh_free(mb_mesh *mesh);

/* Allocates the arrays for the given counts (zeroed); optional arrays only when the flag is set. */
mb_result mb_mesh_alloc(mb_mesh *mesh, size_t vertex_count, size_t triangle_count,
                        int with_normals, int with_colors, int with_uvs, mb_error *err);

/* Deep copy. */
mb_result mb_mesh_copy(const mb_mesh *src, mb_mesh *dst, mb_error *err);

/* A copy of the triangles t of src with keep[t] nonzero, in their order, and of only the
 * vertices they use, in their order (so two meshes with one topology stay alike); UVs,
 * triangle materials and parts follow their triangles, the materials and parts arrays are
 * copied whole. Keeping no
 * triangle is MB_ERR_USAGE. */
mb_result mb_mesh_select_triangles(const mb_mesh *src, const unsigned char *keep, mb_mesh *dst, mb_error *err);

/* Applies p' = s * R p + t to positions (and R to normals). rotation is row-major 3x3 or NULL. */
void mb_mesh_transform(mb_mesh *mesh, double scale, const double rotation[9], const double translation[3]);

/* Checks the invariants mb_mesh_load guarantees; path is used only in the message. */
mb_result mb_mesh_validate(const mb_mesh *mesh, const char *path, int require_uvs, mb_error *err);

typedef struct mb_mesh_stats {
    size_t triangles, vertices;
    double bbox_min[3], bbox_max[3];
    double bbox_diagonal;
    int has_uv, has_normals, has_colors;
    float uv_min[2], uv_max[2];       /* bounds of UV set 0 (zeros if none) */
    size_t degenerate_triangles;      /* zero area in 3D (area <= 1e-12 * diagonal^2) */
    size_t degenerate_uv_triangles;   /* zero area in UV */
    size_t nonmanifold_edges;         /* edges shared by more than two triangles */
    size_t boundary_edges;            /* edges used by one triangle */
    size_t nonmanifold_faces;         /* triangles, in order, that a manifold halfedge mesh of the
                                         welded vertices cannot take (OpenMesh refuses them) */
    size_t material_count;
} mb_mesh_stats;

/* Axis-aligned bounds of the positions into lo/hi (zeros for an empty mesh); returns the
 * diagonal length. */
double mb_mesh_bounds(const mb_mesh *mesh, double lo[3], double hi[3]);

/* Bounds of the mesh's UVs (the loaded set) into uv_min/uv_max, zeros without UVs or
 * triangles; returns how many triangles have zero UV area (at most 1e-12 of the bounds'
 * squared diagonal: all corners on one point or one line). */
size_t mb_mesh_uv_bounds(const mb_mesh *mesh, float uv_min[2], float uv_max[2]);

/* Fills stats. Edge counts weld vertices by exact position. */
mb_result mb_mesh_compute_stats(const mb_mesh *mesh, mb_mesh_stats *stats, mb_error *err);

/* Per-vertex normals averaged over every vertex at the same position (welded), weighted by
 * corner angle, so hard edges and UV seams get one direction. out has 3 * vertex_count floats.
 * Vertices of only degenerate triangles get (0, 1, 0). */
mb_result mb_mesh_welded_normals(const mb_mesh *mesh, float *out, mb_error *err);

/* Per-vertex smooth normals from the topology as given (no welding), angle-weighted. */
mb_result mb_mesh_vertex_normals(const mb_mesh *mesh, float *out, mb_error *err);

/* ---- bake groups: the low poly's parts matched to the high poly's by name (mesh/parts.c) */

#define MB_GROUP_NONE UINT32_MAX

typedef struct mb_part_match_options {
    const char *low_suffixes;  /* comma-separated suffixes a low part's name may end with, ASCII case
                                  ignored; NULL -> "_low,_lo,_lp" */
    const char *high_suffixes; /* the high parts'; NULL -> "_high,_hi,_hp" */
    const char *pairs;         /* explicit pairs "LOW=HIGH,LOW2=HIGH2" of whole part names (case
                                  ignored), matched before the suffixes; NULL: none */
} mb_part_match_options;

typedef struct mb_part_groups {
    size_t group_count;
    mb_part *names;              /* group_count: each group's name (the base name, or a pair's LOW) */
    uint32_t *low_part_groups;   /* per low part (one for a mesh without parts): its group */
    uint32_t *high_part_groups;  /* per high part: its group, MB_GROUP_NONE when no low part matches */
    uint32_t *low_triangle_groups;  /* low->triangle_count: each triangle's group */
    uint32_t *high_triangle_groups; /* high->triangle_count: each triangle's group or MB_GROUP_NONE */
    size_t unmatched_high;       /* high parts in no group (they only occlude, see mb_ao_scope) */
} mb_part_groups;

/* Parts of m as bake groups see them: part_count, or 1 for a mesh without parts (its one part,
 * named ""). */
size_t mb_mesh_part_count(const mb_mesh *m);

/* The name of part p of m; "" for a mesh without parts or p out of range. */
const char *mb_mesh_part_name(const mb_mesh *m, size_t p);

/* Matches low's parts to high's: a part's base name is its name without the longest of its
 * side's suffixes it ends with; a low part joins the group of its base name (groups in order of
 * the low parts), a high part the group of its own base name. A mesh without parts is one part
 * named "". A group without a high part is MB_ERR_INPUT listing the low parts without one; a
 * malformed pair is MB_ERR_USAGE, a pair naming a missing part MB_ERR_INPUT. */
mb_result mb_parts_match(const mb_mesh *low, const mb_mesh *high, const mb_part_match_options *opts,
                         mb_part_groups *out, mb_error *err);

/* Releases the arrays of a match and zeroes it; safe on a zeroed struct. */
void mb_part_groups_free(mb_part_groups *groups);

/* ---------------------------------------------------------------- images (pack/) */

/* A float image, row-major, top row first, channels interleaved, linear values. */
typedef struct mb_image {
    int width, height, channels;
    float *pixels;  /* width * height * channels */
} mb_image;

typedef enum mb_pixel_format {
    MB_FORMAT_DEFAULT = 0, /* U8 for PNG/TGA/TIFF, HALF for EXR */
    MB_FORMAT_U8,
    MB_FORMAT_U16,
    MB_FORMAT_HALF,
    MB_FORMAT_FLOAT
} mb_pixel_format;

typedef struct mb_image_write_options {
    mb_pixel_format format;
    int no_dither;          /* nonzero: plain rounding for 8-bit output (dither is the default) */
    uint32_t dither_seed;   /* dither pattern is a pure function of (x, y, channel, seed) */
    int png_compression;    /* zlib level of PNG files, 1 (fastest) to 9 (smallest); 0 -> 6. The
                               pixels are the same at every level */
    int png_unfiltered;     /* nonzero: PNG rows stored unfiltered instead of libpng's choice per
                               row; same pixels. Noisy or constant data (AO, masks) then encodes
                               faster and smaller, smooth data (normal maps) larger */
} mb_image_write_options;

/* Fills row y (width * channels floats) of the image being written. */
typedef void (*mb_row_fn)(void *user, int y, float *row);

/* Writes an image whose rows come from a callback, so a full-size float buffer is never held.
 * Format by extension (.png .exr .tif/.tiff .tga); always linear, no sRGB/gamma, 4-channel
 * data written as unassociated alpha. Temporary name, renamed when complete. */
mb_result mb_image_write_rows(const char *path, int width, int height, int channels,
                              mb_row_fn rows, void *user, const mb_image_write_options *opts,
                              mb_error *err);

/* Writes a whole in-memory image (same rules as mb_image_write_rows). */
mb_result mb_image_write(const char *path, const mb_image *image,
                         const mb_image_write_options *opts, mb_error *err);

/* Reads any format OIIO reads into floats (unassociated alpha, no colour conversion). */
mb_result mb_image_read(const char *path, mb_image *out, mb_error *err);

void mb_image_free(mb_image *image);

/* ---------------------------------------------------------------- texture lookups (pack/)
 *
 * The images a mesh's materials read (mb_mesh.texture_files, mb_texture_ref), looked up with
 * OpenImageIO's TextureSystem in the OpenImageIO module: each lookup is filtered over its
 * footprint in the texture's UV (a MIP-map lookup, anisotropic, of texels taken as squares:
 * the box filter of the bake's texel footprint), so a texture finer than the sample does not
 * alias. Untiled images are MIP-mapped in memory on first use; sRGB images are decoded to
 * linear before they are MIP-mapped. One system per bake, created and freed explicitly; its
 * cache is its own (no state shared with any other system). Lookups are thread-safe and their
 * results do not depend on the cache's state, the thread or the order of lookups. */
typedef struct mb_texture_system mb_texture_system;

/* The cache limit (MiB of decoded texels) each texture system is made with (OpenImageIO's
 * max_memory_MB, its 2.4 default): past it the cache drops tiles not used lately and reads them
 * again when a lookup needs them (a whole untiled image is one tile, decoded again each time). */
#define MB_TEXTURE_CACHE_MB 1024

/* Opens every texture file of mesh (headers only; pixels are read on first lookup), an
 * embedded image from mesh->texture_file_bytes (which must outlive the system). A file that is
 * missing or not an image, or has fewer channels than a reference reads, is MB_ERR_INPUT
 * naming the file and the material. *out is NULL on failure. */
mb_result mb_texture_system_create(const mb_mesh *mesh, mb_texture_system **out, mb_error *err);

/* Releases the system and its cache; safe on NULL. No lookup may be running. */
void mb_texture_system_free(mb_texture_system *ts);

/* The filtered value of ref's channels [channel, channel + n) (n <= 4) at texture coordinate
 * (s, t) (after ref's transform; glTF's convention, t down), whose footprint is the
 * parallelogram spanned by (dsdx, dtdx) and (dsdy, dtdy), into out[0 .. n); a grey image gives
 * its one channel n times. ref->file must be a file of the mesh the system was made for.
 * Returns 0 (out zeroed) when the image could not be read. */
int mb_texture_lookup(const mb_texture_system *ts, const mb_texture_ref *ref, float s, float t, float dsdx,
                       float dtdx, float dsdy, float dtdy, int n, float *out);

/* The width, height and channels of texture file `file` (mb_texture_ref.file) as its header
 * gives them, read when the system was made (no pixels decoded): what a bake's memory budget
 * counts before the lookups decode it. Returns 0 (zeros) for a file no material's texture
 * reads, or ts NULL. */
int mb_texture_system_image_size(const mb_texture_system *ts, int file, int *width, int *height, int *channels);

/* ---------------------------------------------------------------- channels and layouts (pack/) */

/* What a texel can carry. A layout picks four of these. */
typedef enum mb_channel {
    MB_CH_METALLIC = 0,
    MB_CH_AO,
    MB_CH_DETAIL_MASK,
    MB_CH_SMOOTHNESS,
    MB_CH_ALBEDO_DESATURATED,
    MB_CH_NORMAL_X,          /* tangent-space normal X remapped to [0, 1] */
    MB_CH_NORMAL_Y,          /* tangent-space normal Y remapped to [0, 1] */
    MB_CH_DETAIL_SMOOTHNESS, /* detail-map smoothness variation, 0.5 neutral */
    MB_CH_NORMAL_Z,          /* tangent-space normal Z remapped to [0, 1] (1 = flat) */
    MB_CH_COUNT
} mb_channel;

/* Name of a channel ("metallic", "ao", "detail_mask", "smoothness", ...). */
const char *mb_channel_name(mb_channel ch);

/* A full set of channel values: a plane (width * height floats) or, where plane is NULL,
 * the constant. Constants default to each channel's neutral value via mb_channel_set_init. */
typedef struct mb_channel_set {
    int width, height;
    const float *planes[MB_CH_COUNT];
    float constants[MB_CH_COUNT];
} mb_channel_set;

/* Sets every plane to NULL and every constant to the channel's neutral value
 * (0.5 for the mask map's channels as the specification says; 1 for AO and normal Z). */
void mb_channel_set_init(mb_channel_set *set, int width, int height);

typedef enum mb_transform {
    MB_XF_IDENTITY = 0,
    MB_XF_ONE_MINUS  /* 1 - v, e.g. glTF roughness from smoothness */
} mb_transform;

typedef struct mb_layout_channel {
    mb_channel source;
    mb_transform transform;
} mb_layout_channel;

/* A packed texture: up to four channels, each a source and a transform. Layouts are data. */
typedef struct mb_layout {
    const char *name;         /* "hdrp-mask", "hdrp-detail", "gltf-orm", "normal" */
    int channel_count;        /* 3 or 4 */
    mb_layout_channel channels[4];
} mb_layout;

/* The built-in layout of that name, or NULL. */
const mb_layout *mb_layout_find(const char *name);

/* The built-in layouts, NULL-terminated. */
const mb_layout *const *mb_layout_list(void);

/* Fills row y of the packed image (width * channel_count floats). */
void mb_layout_compose_row(const mb_layout *layout, const mb_channel_set *set, int y, float *row);

/* Composes and writes a layout to path, row by row. */
mb_result mb_layout_write(const char *path, const mb_layout *layout, const mb_channel_set *set,
                          const mb_image_write_options *opts, mb_error *err);

/* ---------------------------------------------------------------- glTF export (pack/) */

/* One low-poly material's own maps in an exported glTF (mb_gltf_export_options.material_maps):
 * relative URIs, NULL for none, as orm_uri, mask_uri and normal_uri below. */
typedef struct mb_gltf_material_maps {
    const char *orm_uri, *mask_uri, *normal_uri;
} mb_gltf_material_maps;

typedef struct mb_gltf_export_options {
    const char *orm_uri;   /* relative URI of the ORM image, default "orm.png" */
    const char *mask_uri;  /* relative URI of the HDRP mask map, default "mask.png" */
    const char *normal_uri; /* relative URI of the tangent-space normal map (normalTexture), or NULL */
    int exact_uris;        /* nonzero: orm_uri and mask_uri are taken as given, NULL meaning none */
    int has_factors;       /* nonzero: without an ORM image, these are the material's factors */
    float metallic_factor, roughness_factor;
    const char *material_name; /* default "maskbake" */
    int binary;            /* nonzero: write a .glb (the buffer embedded) */
    int uv_set;            /* > 0 with lower_uvs: low->uvs is TEXCOORD_<uv_set> (the baked set)
                              and the textures' texCoord is uv_set */
    const float *const *lower_uvs; /* uv_set arrays of 6 * triangle_count per-corner UVs: the
                                      low poly's TEXCOORD_0 .. TEXCOORD_<uv_set - 1>, in its
                                      triangle order, written so the file keeps its sets */
    const mb_gltf_material_maps *material_maps; /* non-NULL: low->material_count entries (one texture
                                      set per material, as --per-material bakes). The file keeps
                                      low's materials (names, base colours), one primitive per
                                      material used, each with its own maps; orm_uri, mask_uri,
                                      normal_uri and material_name are then unused. Each material's
                                      normals and tangents are computed on its triangles alone,
                                      as a bake of that material alone encodes the normal map */
} mb_gltf_export_options;

/* Writes the low poly as glTF 2.0 (path.gltf + path.bin, or .glb): POSITION, NORMAL (welded
 * averaged if the mesh has none), TEXCOORD_0, TANGENT (MikkTSpace-compatible), one material
 * whose occlusion and metallicRoughness textures are the ORM image (factors 1), whose
 * normalTexture is the normal map when given, and whose extras name the mask map. Without an
 * ORM image the factors are the given ones (or 1). Vertices are split where per-corner UVs
 * differ. Atomic writes. */
mb_result mb_gltf_export(const char *path, const mb_mesh *low, const mb_gltf_export_options *opts,
                         mb_error *err);

/* ---------------------------------------------------------------- bake (bake/) */

/* Signals: what a bake computes. bake/ knows signals, not channels: which layout channel a
 * signal lands in is the front end's business. Each baked signal is a plane of width * height
 * floats. */
typedef enum mb_signal {
    MB_SIG_AO = 0,                 /* "ao": unoccluded cosine-weighted fraction, 1 = open */
    MB_SIG_NORMAL_VARIANCE,        /* "normal-variance": spread of the high poly's shading normals
                                      over the texel footprint, in [0, 1] (0 = flat): the vMF
                                      variance doubled, min(1, 2 / (4 kappa)), i.e. the alpha^2
                                      that filtered-smoothness adds */
    MB_SIG_FILTERED_SMOOTHNESS,    /* "filtered-smoothness": base smoothness with the spread folded
                                      in (vMF fit, variances add; HDRP conversions). The front end
                                      maps the source name "normal-variance" on a SMOOTHNESS
                                      channel to this signal. */
    MB_SIG_CURVATURE,              /* "curvature": signed mean curvature of the high poly,
                                      normalised scale-free to [0, 1]: 0.5 flat, > 0.5 convex */
    MB_SIG_CAVITY,                 /* "cavity": the concave part, 0 = flat or convex .. 1 */
    MB_SIG_VERTEX_COLOR_R, MB_SIG_VERTEX_COLOR_G, MB_SIG_VERTEX_COLOR_B, MB_SIG_VERTEX_COLOR_A,
                                   /* "vertex-color.r" ... the high poly's colours at the hit */
    MB_SIG_MATERIAL_METALLIC,      /* "material.metallic": the high poly's material at the hit */
    MB_SIG_MATERIAL_ROUGHNESS,     /* "material.roughness" (perceptual) */
    MB_SIG_LOW_MATERIAL_METALLIC,  /* "low-material.metallic": the low poly's own material */
    MB_SIG_LOW_MATERIAL_ROUGHNESS, /* "low-material.roughness" */
    MB_SIG_NORMAL_X, MB_SIG_NORMAL_Y, MB_SIG_NORMAL_Z,
                                   /* "normal.x|y|z": tangent-space normal of the high poly in the
                                      low poly's MikkTSpace frame, remapped v * 0.5 + 0.5 (flat =
                                      0.5, 0.5, 1); Y per opts.normal_convention */
    MB_SIG_MATERIAL_BASE_COLOR_R, MB_SIG_MATERIAL_BASE_COLOR_G, MB_SIG_MATERIAL_BASE_COLOR_B,
                                   /* "material.base-color.r|g|b": the hit's linear base colour */
    MB_SIG_BENT_NORMAL_X, MB_SIG_BENT_NORMAL_Y, MB_SIG_BENT_NORMAL_Z,
                                   /* "bent-normal.x|y|z": the mean unoccluded direction of the AO
                                      hemisphere (cosine-weighted, the AO rays' own), in the normal
                                      map's MikkTSpace frame (or object space: opts.bent_normal_object),
                                      remapped v * 0.5 + 0.5; Y per opts.normal_convention */
    MB_SIG_THICKNESS,              /* "thickness": mean distance to the far side along cosine rays
                                      about the inverted normal, each capped at the thickness
                                      distance D, over D (stats.thickness_distance): 1 = D or more */
    MB_SIG_HEIGHT,                 /* "height": signed distance from the low poly to the projection's
                                      hit along the projection direction (+ = outward), mapped from
                                      [stats.height_min, stats.height_max] to [0, 1] */
    MB_SIG_OBJECT_NORMAL_X, MB_SIG_OBJECT_NORMAL_Y, MB_SIG_OBJECT_NORMAL_Z,
                                   /* "object-normal.x|y|z": the high poly's shading normal in its own
                                      (object) frame, remapped v * 0.5 + 0.5 */
    MB_SIG_POSITION_X, MB_SIG_POSITION_Y, MB_SIG_POSITION_Z,
                                   /* "position.x|y|z": the hit in the object frame, mapped from
                                      [stats.position_min, stats.position_max] to [0, 1] per axis */
    MB_SIG_ID_R, MB_SIG_ID_G, MB_SIG_ID_B,
                                   /* "id.r|g|b": the colour (mb_id_color) of the region the hit lies
                                      in (opts.id_source): the region most of the texel's samples hit */
    MB_SIG_MATERIAL_BASE_COLOR_DESATURATED, /* "material.base-color.desaturated": the Rec.709
                                   luminance of the texel's linear base colour (material.base-color.*),
                                   sRGB-encoded as an albedo image stores it: the HDRP detail map's R
                                   (desaturated albedo) from the high poly's base colour */
    MB_SIG_MATERIAL_OCCLUSION,     /* "material.occlusion": the occlusion the high poly's material
                                   bakes in at the hit (glTF occlusionTexture's R, 1 + strength
                                   (R - 1)), 1 = open; 1 where a material has no such texture */
    MB_SIG_COUNT
} mb_signal;
/* A set of signals: bit s for signal s (MB_SIGNAL_BIT). */
typedef uint64_t mb_signal_set;
#define MB_SIGNAL_BIT(s) ((mb_signal_set)1u << (unsigned)(s))
#define MB_SIGNAL_ALL (MB_SIGNAL_BIT(MB_SIG_COUNT) - 1u)

/* The signal's name as above; "unknown" out of range. */
const char *mb_signal_name(mb_signal s);

/* The signal of that name (exact, case-sensitive); MB_SIG_COUNT when unknown. */
mb_signal mb_signal_from_name(const char *name);

/* What invalid texels (uncovered, or missed by the projection) hold before padding: ao and
 * material.occlusion 1,
 * normal.x and .y 0.5, normal.z 1 (bent-normal alike), object-normal 0.5, curvature 0.5,
 * filtered-smoothness 0.5 (the default base; a bake uses its resolved base), others 0. */
float mb_signal_neutral(mb_signal s);

/* What the id signal tells apart: regions of the high poly, numbered 0, 1, ... */
typedef enum mb_id_source {
    MB_ID_DEFAULT = 0,  /* MB_ID_MATERIAL when the high poly has materials, else MB_ID_PART */
    MB_ID_MATERIAL,     /* one region per material (its index) */
    MB_ID_PART,         /* one per connected part (triangles sharing vertex indices), in order of
                           each part's first triangle */
    MB_ID_VERTEX_COLOR, /* one per distinct 8-bit RGB colour of a triangle's first corner, in order
                           of first use */
    MB_ID_COUNT
} mb_id_source;

/* "material", "part", "vertex-color" ("default" for MB_ID_DEFAULT); NULL out of range. */
const char *mb_id_source_name(mb_id_source source);

/* Region index's colour in the id map (linear values in [0, 1]): hues a golden-ratio step apart,
 * saturation and value cycling through 5 and 7 levels, so neighbouring indices differ strongly;
 * the same for an index in every bake, and distinct in 8 bits for the first 4096 (tested). */
void mb_id_color(uint32_t index, float rgb[3]);

typedef enum mb_normal_convention {
    MB_NORMAL_OPENGL = 0,  /* +Y: green points to the top of the image (glTF, Unity, Blender) */
    MB_NORMAL_DIRECTX      /* -Y: green flipped (Unreal, 3ds Max) */
} mb_normal_convention;

/* Progress: stage name ("scene", "bake", "padding"), fraction done in [0, 1], seconds since
 * the stage began. Called from one thread at a time, at most about 10 times a second. */
typedef void (*mb_progress_fn)(void *user, const char *stage, double fraction, double elapsed_seconds);

/* Where the AO rays of a texel go on the hemisphere (bake/sampler.h documents each). */
typedef enum mb_sampler_kind {
    MB_SAMPLER_DEFAULT = 0, /* sobol: the most accurate per ray on bench_accuracy */
    MB_SAMPLER_RANDOM,      /* independent random points; error falls as samples^-1/2 */
    MB_SAMPLER_STRATIFIED,  /* a jittered grid laid out for the sample count */
    MB_SAMPLER_SOBOL,       /* Owen-scrambled Sobol (0,2)-sequence, scrambled per texel */
    MB_SAMPLER_COUNT
} mb_sampler_kind;

/* "random", "stratified", "sobol" ("default" for MB_SAMPLER_DEFAULT); NULL when out of range. */
const char *mb_sampler_name(mb_sampler_kind kind);

/* The concrete sampler a kind means (MB_SAMPLER_DEFAULT -> MB_SAMPLER_SOBOL); others unchanged. */
mb_sampler_kind mb_sampler_resolve(mb_sampler_kind kind);

#define MB_PADDING_NONE (-1)
#define MB_PADDING_INFINITE (-2)

/* What a projection hit on a back-facing high-poly surface does. Back-facing: the surface
 * normal the AO hemisphere stands on (the geometric normal turned to the shading normal's
 * side) points away from the side the projection comes from (the low poly's outward normal,
 * or the cage). An inside-out export (reversed winding) makes every hit back-facing. */
typedef enum mb_backface_mode {
    MB_BACKFACE_FLIP = 0, /* keep the hit, turn its hemisphere towards the projection's side */
    MB_BACKFACE_IGNORE,   /* skip back-facing surfaces: the ray goes on to a front face or misses */
    MB_BACKFACE_KEEP,     /* keep the hit and its normals as they are */
    MB_BACKFACE_AUTO      /* Blender's rule (KEEP) where the shape does not say otherwise: the high
                             poly's closed parts that face inward (negative enclosed volume:
                             mb_bake_stats.inside_out_triangles) are turned the right way, and a
                             back-facing hit on a closed part (the search started inside it) is
                             flipped; an open part's back is kept as it is */
} mb_backface_mode;

/* Which hit of the projection search wins when no cage is given (bake/project.h). With a cage
 * the cage ray's first hit always wins. */
typedef enum mb_projection_rule {
    MB_PROJECTION_CAGE_FIRST = 0, /* the first hit of the ray cast inward from ray_front outside the
                                     surface: a cage made by pushing the low poly out by ray_front, as
                                     Blender's cage extrusion and Marmoset's offset cage cast. An outer
                                     shell wins over what it encloses (a helmet's padding, a
                                     character's teeth), so enclosed parts bake no black blobs */
    MB_PROJECTION_NEAREST         /* the hit nearest the low-poly surface, outside or inside it */
} mb_projection_rule;

/* How Embree builds the high poly's BVH. The bake's results do not depend on it except where a
 * projection ray meets two triangles at the same distance (a shared edge), and then by rounding. */
typedef enum mb_bvh_build {
    MB_BVH_MEDIUM = 0, /* binned SAH: the lowest build + trace time from 2048² maps up
                          (docs/benchmarks.md) */
    MB_BVH_LOW,        /* Morton: builds in a quarter to a half of the time, traces 6-17% slower;
                          faster in all up to about 8 AO rays a high-poly triangle (docs/benchmarks.md) */
    MB_BVH_HIGH        /* Embree's best quality: no faster than MEDIUM under the robust flag */
} mb_bvh_build;

/* UVs outside [0, 1]. Each low-poly triangle belongs to the integer UV tile its UV centroid
 * lies in, (floor(u_c), floor(v_c)). A triangle that still leaves [0, 1] after the rule is
 * clipped to it and counted (mb_bake_stats.uv_clipped_triangles). */
typedef enum mb_uv_wrap {
    MB_UV_WRAP_REPEAT = 0, /* shift every triangle by its tile: all tiles bake into one map,
                              as a REPEAT sampler reads it; a chart crossing a tile edge stays
                              whole where each triangle's centroid decides */
    MB_UV_WRAP_CLIP        /* no shift: only what lies in [0, 1] bakes */
} mb_uv_wrap;

/* The texel footprint's positions per texel (mb_bake_options.footprint_samples): the default,
 * the default's count for a texel whose first positions' normals spread (bake/footprint.h),
 * both chosen from bench_footprint's curve (docs/benchmarks.md "Texel footprint"), and the
 * largest. */
#define MB_FOOTPRINT_SAMPLES_DEFAULT 16
#define MB_FOOTPRINT_SAMPLES_REFINED 1024
#define MB_FOOTPRINT_SAMPLES_MAX 4096

/* The texel-space denoiser of ray-estimated signals (AO, bent normal, thickness), run before
 * padding (bake/denoise.h): an edge-avoiding a-trous filter that never mixes texels of different
 * UV islands, nor across a seam, step or fold of the high poly, with weights from each texel's
 * own variance (AO's binomial, thickness's from its chords). */
typedef enum mb_denoise_mode {
    MB_DENOISE_OFF = 0, /* each texel from its own rays alone */
    MB_DENOISE_ON
} mb_denoise_mode;

typedef struct mb_bake_options {
    int width, height;      /* texels; 0 -> 2048 */
    int samples;            /* AO rays per texel; 0 -> 64 */
    double ao_distance;     /* scene units; 0 -> 10% of the high poly's bbox diagonal; INFINITY = unlimited */
    double ray_front;       /* projection search outward along the normal; 0 -> 5% of the low poly's bbox diagonal */
    double ray_back;        /* projection search inward; 0 -> 5% of the low poly's bbox diagonal */
    const mb_mesh *cage;    /* explicit cage, same topology as the low poly, or NULL */
    int supersample;        /* K: K x K sub-texel positions; the AO rays are spread over them; 0 -> 1 */
    int footprint_samples;  /* positions per texel of the texel footprint (bake/footprint.h);
                               at most 4096. 0: normal-variance reads 16, 1024 where the
                               16's normals spread (l < 0.996), 64 where they move a glossy
                               base far (bake/footprint.h), and the normal,
                               curvature, vertex colours, materials, object normal, position
                               and height read the projection's K x K positions; N > 0: all
                               of them read N footprint positions */
    int padding;            /* texels of dilation; 0 -> 16; MB_PADDING_NONE; MB_PADDING_INFINITE */
    uint64_t seed;          /* random stream key; 0 is a valid seed */
    mb_sampler_kind sampler; /* AO ray directions; 0 -> MB_SAMPLER_SOBOL */
    /* Adaptive AO sampling (off when ao_error is 0): each texel traces samples_min, then doubles
     * until the 95% confidence half-width of its AO is at most ao_error, or samples_max rays
     * (bake/adaptive.h). samples and the supersample ray spreading then do not apply. */
    double ao_error;        /* target half-width, > 0 to enable */
    int samples_min;        /* power of two >= 8; 0 -> 16 */
    int samples_max;        /* power of two >= samples_min, <= 2^20; 0 -> 1024 */
    int threads;            /* 0 -> all cores */
    int floor;              /* nonzero: an infinite ground plane at the high poly's lowest y occludes */
    int tile_size;          /* texels per tile side; 0 -> 64 */
    mb_backface_mode backface; /* back-facing projection hits; 0 -> MB_BACKFACE_FLIP */
    mb_projection_rule projection; /* which hit wins without a cage; 0 -> MB_PROJECTION_CAGE_FIRST */
    mb_bvh_build bvh;       /* the high poly's BVH build; 0 -> MB_BVH_MEDIUM */
    mb_uv_wrap uv_wrap;     /* UVs outside [0, 1]; 0 -> MB_UV_WRAP_REPEAT */
    mb_denoise_mode denoise; /* ray-estimated signals; 0 -> MB_DENOISE_OFF; not with sharding */
    mb_signal_set signals;  /* MB_SIGNAL_BIT set of the signals to bake (see signals_given) */
    int signals_given;      /* nonzero: `signals` is the exact set, possibly empty (then only the
                               coverage is rasterized and no high poly is needed); zero: AO only */
    int has_base_smoothness; /* nonzero: base_smoothness is the base of filtered-smoothness */
    float base_smoothness;  /* in [0, 1]; default: 1 - the high poly's material roughness (factor x
                               texture) at the hit, 0.5 where the high poly has no material */
    mb_normal_convention normal_convention; /* of normal.y and bent-normal.y; default OpenGL (+Y) */
    int bent_normal_object; /* nonzero: bent-normal in object space rather than tangent space */
    double thickness_distance; /* D of the thickness signal, scene units; 0 -> 10% of the high poly's
                               bbox diagonal (a scale-free default) */
    int height_range_given; /* nonzero: height maps [height_min, height_max] (scene units) to
                               [0, 1]; zero: the bake's own min and max over its valid texels
                               (a sharded bake then needs the range) */
    double height_min, height_max;
    mb_id_source id_source; /* regions of the id signal; 0 -> MB_ID_DEFAULT */
    /* Sharding (both 0: unsharded). Tile t belongs to shard (t mod shard_count) + 1: interleaved
     * tiles spread dense and empty regions of the atlas evenly over the shards. A sharded bake
     * bakes only shard shard_index's tiles and skips padding (mb_bake_shard_merge, mb_bake_pad). */
    int shard_index;        /* K in [1, shard_count] */
    int shard_count;        /* N */
    mb_progress_fn progress;
    void *progress_user;
    /* Cancellation: when set, polled once per tile from any worker thread (concurrently, so it
     * must be thread-safe, e.g. read an atomic flag); a nonzero return stops the bake after the
     * tiles in flight, and mb_bake returns MB_ERR_FAILED "bake: cancelled". Also polled during
     * the scene build. NULL: never cancelled. */
    int (*cancel)(void *user);
    void *cancel_user;
    /* A scene of this bake's high poly built by mb_high_scene_build, traced instead of building
     * one (several bakes share its BVH); NULL: mb_bake builds and frees its own. It must have
     * been built from the same high pointer with options that shape the scene alike
     * (mb_bake_options_same_scene), else MB_ERR_USAGE. It stays the caller's. */
    const struct mb_high_scene *scene;
    /* The high poly's textures (mb_texture_system_create of this high poly), looked up by the
     * material signals and, for its normal map, by the signals that read the shading normal;
     * NULL: mb_bake opens its own when such a signal reads a textured high poly, and frees it.
     * It stays the caller's. */
    const mb_texture_system *textures;
    /* Bake groups (mb_bake_grouped sets these): non-NULL, high->triangle_count entries, and the
     * projection meets only the high triangles t with projection_groups[t] == projection_group;
     * the others are passed through and only occlude. NULL: every triangle. */
    const uint32_t *projection_groups;
    uint32_t projection_group;
} mb_bake_options;

/* ---- a high poly's scene shared between bakes */

/* An Embree scene (device, BVH, unit frame, optional floor) of one high poly, as mb_bake would
 * build it; read-only once built, so any number of bakes may trace it at the same time. */
typedef struct mb_high_scene mb_high_scene;

/* Builds the scene a bake with opts builds for high: the same unit frame, BVH settings and
 * floor (opts->threads build it; opts->progress sees stage "scene"; opts->cancel may stop it).
 * high must outlive the scene. *out is NULL on failure. */
mb_result mb_high_scene_build(const mb_mesh *high, const mb_bake_options *opts, mb_high_scene **out,
                              mb_error *err);

/* Nonzero when bakes with a and b build the same scene from one high poly: every option that
 * shapes the BVH or the frame is equal (today the floor; threads, progress and the sampling do
 * not matter). A cache of scenes keys on this and the high poly. */
int mb_bake_options_same_scene(const mb_bake_options *a, const mb_bake_options *b);

/* Nonzero when a bake with opts samples its high poly's textures: a planned pass reads its
 * material textures or its normal map (the pass table's reads_textures and shading_normal).
 * The high poly is then loaded with the UV sets they sample (mb_load_options.texture_uvs). */
int mb_bake_reads_high_textures(const mb_bake_options *opts);

/* Wall seconds the scene's BVH build took. */
double mb_high_scene_build_seconds(const mb_high_scene *scene);

/* Bytes the scene holds (Embree's BVH and buffers, the local vertices and normals); the mesh
 * it was built from is not counted. */
size_t mb_high_scene_bytes(const mb_high_scene *scene);

/* Releases the scene; safe on NULL. No bake may be tracing it. */
void mb_high_scene_free(mb_high_scene *scene);

/* The plan: which passes run and why. A pass is a table entry in bake/ (bake/pass.h), one file
 * per pass. Passes: "projection", "footprint", "ao", "normal", "normal-variance", "curvature",
 * "vertex-color", "material", "low-material", "bent-normal", "thickness", "height",
 * "object-normal", "position", "id". */
#define MB_MAX_PASSES 24
typedef struct mb_plan_pass {
    const char *name;           /* static string */
    mb_signal_set signals;      /* requested signals this pass writes (MB_SIGNAL_BIT set) */
    mb_signal_set needed_by;    /* the requested signals it writes, and those of the passes it feeds
                                   ("projection": every one that reads hits; "ao": the bent normal) */
    int reads_high;             /* needs the high poly (scene + projection) */
    int traces_rays;            /* casts rays: the projection, the footprint and ao; 0 when no
                                   covered texel needs any */
    uint64_t estimated_rays;    /* upper bound for the given size and samples: every covered
                                   sample position hits (every texel covered when low is NULL);
                                   adaptive AO: samples_max rays per covered texel */
} mb_plan_pass;

typedef struct mb_bake_plan {
    int pass_count;
    mb_plan_pass passes[MB_MAX_PASSES]; /* dependency order: projection first */
    int needs_high;             /* the high poly must be loaded and a BVH built */
    int needs_scene;            /* a BVH is built (== needs_high today) */
    uint64_t estimated_rays;    /* sum over the passes */
    mb_signal_set signals;      /* the requested signals (the default set resolved) */
    int width, height;          /* the resolved size, samples and supersample the estimates */
    int samples, supersample;   /* count (mb_bake_options' zeros resolved to their defaults) */
    int footprint_samples;      /* the texel footprint's positions per texel, resolved */
} mb_bake_plan;

/* Plans the passes the options' signals need: a walk from each requested signal back through
 * the pass table. low may be NULL (ray estimates then assume every texel is covered); with low,
 * its coverage is rasterized so the estimates count covered sample positions exactly.
 * MB_ERR_USAGE for invalid options (sizes, unknown signal bits). */
mb_result mb_bake_plan_passes(const mb_mesh *low, const mb_bake_options *opts, mb_bake_plan *plan,
                              mb_error *err);

/* What one pass cost in a bake. seconds are summed over the worker threads (thread-seconds), so
 * with T threads the passes together take about T times seconds_bake. */
typedef struct mb_pass_stats {
    const char *name;           /* static string, as in the plan */
    uint64_t rays;              /* rays the pass cast itself */
    uint64_t texels;            /* texels the pass gave a value from samples (not the neutral) */
    double seconds;
} mb_pass_stats;

typedef struct mb_bake_stats {
    uint64_t texels;            /* width * height */
    uint64_t covered_texels;    /* texels some low-poly triangle covers */
    uint64_t miss_texels;       /* covered texels whose projection found no high-poly surface */
    uint64_t overlap_texels;    /* texels more than one triangle covers (first by index wins) */
    uint64_t ao_zero_texels;    /* covered texels that met the high poly and baked AO exactly 0
                                   (every AO ray occluded): many of them are the black blobs of a
                                   projection that lands on enclosed surfaces */
    uint64_t rays_projection;   /* every projection ray: the projection pass's and the footprint's
                                   (the passes table counts each under its own entry) */
    uint64_t rays_ao;
    uint64_t rays_thickness;    /* the thickness pass's own rays */
    uint64_t projection_samples;  /* covered sample positions projected: the projection's
                                     (texels x K^2 at most) plus the footprint's (texels x
                                     footprint_samples at most) */
    uint64_t projection_hits;     /* of those, the ones whose rays met the high poly (with
                                     MB_BACKFACE_IGNORE also those that met only back faces) */
    uint64_t backface_hits;       /* of those, the ones that met a back-facing surface */
    uint64_t inside_out_triangles; /* MB_BACKFACE_AUTO: high-poly triangles of closed parts that face
                                     inward, baked with their normals turned (else 0) */
    uint64_t outside_in_disagreements; /* of those, under MB_PROJECTION_NEAREST without a cage, the
                                     ones whose nearest hit is not the first surface met coming in
                                     from outside (MB_PROJECTION_CAGE_FIRST's hit): both are known
                                     from the one ray, so no ray is added. 0 under other rules */
    uint64_t uv_clipped_triangles; /* low-poly triangles partly outside [0, 1] after the wrap rule */
    uint64_t cage_vertices_not_enclosing; /* cage vertices on or under the low poly (no --cage: 0) */
    double seconds_scene_build;
    double seconds_bake;
    double seconds_padding;
    double seconds_denoise;     /* the denoiser's wall seconds (0 when off) */
    int threads;
    uint64_t seed;
    int scene_built;            /* nonzero when a pass traced an Embree scene of the high poly (its own,
                                   or opts.high_scene: then seconds_scene_build is 0) */
    int pass_count;             /* passes that ran, in plan order */
    mb_pass_stats passes[MB_MAX_PASSES];
    /* The resolved options (defaults filled in). */
    int width, height, samples, supersample, padding, tile_size;
    int footprint_samples;      /* resolved: positions per texel of the footprint */
    int footprint_everywhere;   /* footprint_samples was given: every averaged signal reads it */
    mb_sampler_kind sampler;    /* never MB_SAMPLER_DEFAULT */
    double ao_error;            /* 0 when adaptive sampling is off */
    int samples_min, samples_max; /* adaptive bounds (0 when off) */
    double ao_distance, ray_front, ray_back;
    mb_backface_mode backface;
    mb_projection_rule projection;
    mb_bvh_build bvh;
    mb_uv_wrap uv_wrap;
    mb_denoise_mode denoise;    /* MB_DENOISE_ON only when a baked signal was filtered */
    mb_signal_set signals;      /* the signals baked */
    /* Ranges of the signals that map scene units to [0, 1] (0 where not baked): */
    double thickness_distance;  /* D: thickness 1 = D scene units */
    double height_min, height_max; /* height 0 and 1 (the given range, or the bake's own) */
    double position_min[3], position_max[3]; /* position 0 and 1 per axis: the high poly's bounds
                                   (an axis with no extent gets the largest extent, centred) */
    mb_id_source id_source;     /* resolved (never MB_ID_DEFAULT) when id is baked */
    uint32_t id_count;          /* regions the high poly has under id_source */
    int shard_index, shard_count; /* as asked (0, 0 unsharded) */
    int tiles_total;            /* tiles of the whole atlas */
    int tiles_baked;            /* tiles this bake ran (tiles_total unless sharded) */
} mb_bake_stats;

typedef struct mb_bake_result {
    int width, height;
    float *signals[MB_SIG_COUNT]; /* baked planes (width * height), NULL where not baked */
    uint8_t *coverage;            /* 1 where a low-poly triangle covers the texel */
    uint8_t *miss;                /* 1 where covered but the projection missed */
    /* Adaptive AO only (ao_error > 0 and the ao signal baked; else NULL): per texel, the AO rays
     * traced and the 95% half-width reached; 0 where no projection hit. Not signals: never padded. */
    float *ao_rays;
    float *ao_error;
    /* Sharded bakes only (else 0 / NULL): the validity padding grows each group of signals from,
     * for passes that keep their own (valid_signals[i] from valid[i]); every other baked signal
     * pads from coverage && !miss. */
    int valid_count;
    mb_signal_set valid_signals[MB_MAX_PASSES];
    uint8_t *valid[MB_MAX_PASSES];
    mb_bake_stats stats;
} mb_bake_result;

/* Bakes the requested signals of high onto low's UV atlas. low needs UVs; high may be NULL when
 * no requested signal reads it (the plan's needs_high). Deterministic: the same meshes, options
 * and seed give the same bits for any thread count and tile size. */
mb_result mb_bake(const mb_mesh *low, const mb_mesh *high, const mb_bake_options *opts,
                  mb_bake_result *out, mb_error *err);

void mb_bake_result_free(mb_bake_result *result);

/* The shard (1..shard_count) texel (x, y) belongs to under stats' size, tile size and
 * shard_count; 1 when unsharded. */
int mb_bake_shard_of_texel(const mb_bake_stats *stats, int x, int y);

/* Allocates dst as an empty result of part's shape (size, planes, validity groups, stats
 * copied), zeroed, for mb_bake_shard_merge. MB_ERR_NOMEM leaves dst empty. */
mb_result mb_bake_shard_init(mb_bake_result *dst, const mb_bake_result *part, mb_error *err);

/* Copies part's texels of its own shard (every plane, coverage, miss, validity, adaptive
 * diagnostics) into dst, which has the same size, signals and valid groups (e.g. a zeroed copy
 * of the first part's shape). MB_ERR_INPUT when the shapes differ. Counts are not touched. */
mb_result mb_bake_shard_merge(mb_bake_result *dst, const mb_bake_result *part, mb_error *err);

/* Pads the baked planes of an unpadded result in place, exactly as mb_bake pads an unsharded
 * bake (stats.padding, stats.signals, the valid groups); sets stats.seconds_padding. */
mb_result mb_bake_pad(mb_bake_result *result, mb_progress_fn progress, void *progress_user, mb_error *err);

/* ---- bake groups (bake/groups.c): parts baked without exploding the asset */

/* What a bake group's AO sees. */
typedef enum mb_ao_scope {
    MB_AO_SCOPE_ALL = 0, /* the whole high poly occludes (parts shadow each other where they touch;
                            Marmoset's "ignore groups"); the projection still sees only the group */
    MB_AO_SCOPE_GROUP    /* only the group's own high parts: each group bakes as it would alone */
} mb_ao_scope;

typedef struct mb_bake_groups {
    size_t group_count;
    const uint32_t *low_groups;  /* low->triangle_count: each low triangle's group (< group_count), or
                                    MB_GROUP_NONE: not baked */
    const uint32_t *high_groups; /* high->triangle_count: each high triangle's group, or MB_GROUP_NONE:
                                    met by no projection, an occluder under MB_AO_SCOPE_ALL */
    mb_ao_scope ao_scope;
    mb_bake_stats *group_stats;  /* NULL, or group_count entries: each group's own bake's figures (zero
                                    for a group without low triangles) */
} mb_bake_groups;

/* Bakes each group's low triangles from its high triangles alone, into one result. Under
 * MB_AO_SCOPE_GROUP a group is mb_bake of the low and high triangles of that group
 * (mb_mesh_select_triangles, the cage's alike), so its texels are the bits of that bake and its
 * distances default to its own meshes' diagonals. Under MB_AO_SCOPE_ALL a group is mb_bake of its
 * low triangles against the whole high poly (one scene, opts->scene if given, else built once)
 * with projection_groups set, so the others only occlude. A texel covered by several
 * groups takes the first group's; padding runs once over the whole atlas. out->stats: the sums
 * of rays, seconds and passes, the counts of the merged atlas and the first group's resolved
 * options. Not with sharding, the denoiser, or height without a given range (MB_ERR_USAGE); a
 * group with low triangles and no high ones is MB_ERR_INPUT. */
mb_result mb_bake_grouped(const mb_mesh *low, const mb_mesh *high, const mb_bake_options *opts,
                          const mb_bake_groups *groups, mb_bake_result *out, mb_error *err);

/* Adds the work of st into sum: rays, projection samples, hits and back faces, clipped
 * triangles, cage vertices, the seconds and the per-pass figures (pass by pass: one plan). The
 * atlas counts (texels, coverage, misses, tiles) are the caller's to combine. */
void mb_bake_stats_add_work(mb_bake_stats *sum, const mb_bake_stats *st);

/* ---- UV atlas facts (bake/raster.c: the rasterizer's own rules) */

/* The integer UV tile (floor of the UV centroid, computed in double) of a triangle's corner
 * UVs (u0 v0 u1 v1 u2 v2): the shift MB_UV_WRAP_REPEAT subtracts. */
void mb_raster_uv_tile(const float uv[6], double tile[2]);

/* Fraction of covered texels at resolution res x res that two or more triangles of low (which
 * needs UVs) cover, under the default wrap rule; 0 when nothing is covered. */
mb_result mb_raster_uv_overlap(const mb_mesh *low, int res, double *fraction, mb_error *err);

/* ---- UDIM tiles (bake/udim.c): which tile each triangle of a low poly's UVs belongs to and
 * which tiles a mesh uses, for a bake of one texture set per tile.
 *
 * A tile is 1001 + column + 10 * row, for u in [column, column + 1) and v in [row, row + 1)
 * counted upwards (Mari's and Substance's numbering, v as OBJ stores it). A triangle belongs to
 * the tile of its UV centroid, the tile mb_raster_uv_tile gives and MB_UV_WRAP_REPEAT moves
 * it from (maskbake's UVs run downwards, so row = -that tile's v). Tiles 1001..1100 exist.
 */

#define MB_UDIM_FIRST 1001
#define MB_UDIM_COUNT 100 /* tiles 1001..1100: ten columns, ten rows */
#define MB_UDIM_NAME_DEFAULT ".<UDIM>" /* mask.png -> mask.1001.png (Mari, Substance) */
#define MB_UDIM_NAME_MAX 64 /* bytes of a pattern, and of its expansion */

/* The UDIM tile of triangle t of m (which has UVs), or 0 when its UV centroid lies in none
 * (u or the upward v outside [0, 10), or not finite). */
int mb_udim_of_triangle(const mb_mesh *m, size_t t);

/* Expands a tile's file-name pattern (what goes before a file's extension; "" means
 * MB_UDIM_NAME_DEFAULT) for tile udim into out (size bytes): <UDIM> is the tile, <U> and <V> its
 * column and row counted from 1 (Mudbox's "_u1_v1" is "_u<U>_v<V>"). Returns 0, with why (n
 * bytes) saying what is wrong, for a pattern that is not one: another <token>, a byte other than
 * ASCII letters, digits, '-', '_' and '.', neither <UDIM> nor both <U> and <V> (two tiles would
 * share a name), or longer than MB_UDIM_NAME_MAX. */
int mb_udim_name(const char *pattern, int udim, char *out, size_t size, char *why, size_t n);

/* Marks the tiles the triangles of m use: used[g * MB_UDIM_COUNT + i] = 1 for tile
 * MB_UDIM_FIRST + i, with g the triangle's material when by_material (used then holds
 * m->material_count * MB_UDIM_COUNT bytes), else 0 (MB_UDIM_COUNT bytes); the caller zeroes it.
 * MB_ERR_INPUT naming path, the first such triangle and the UVs' range when a triangle lies in
 * no tile. */
mb_result mb_udim_tiles_used(const mb_mesh *m, const char *path, int by_material, unsigned char *used,
                             mb_error *err);

/* The texture sizes mb_bake accepts: at most MB_BAKE_MAX_SIDE texels a side and
 * MB_BAKE_MAX_TEXELS texels in all (so 65536 x 32768, or 46340 x 46340, not 65536 x 65536). */
#define MB_BAKE_MAX_SIDE 65536
#define MB_BAKE_MAX_TEXELS ((uint64_t)1 << 31)

/* ---------------------------------------------------------------- channel sources (pack/source.c)
 *
 * What fills a layout channel: an expression over constants, baked signals and images. One
 * grammar serves `maskbake bake` (CLI shorthands and job files) and `maskbake pack`:
 *
 *   source   := call | primary
 *   call     := invert(source) | remap(source, lo, hi) | smoothstep(source, a, b)
 *             | gamma(source, g) | min(source, source) | max(source, source) | mul(source, source)
 *   primary  := (NUMBER | SIGNAL | IMAGE | 'QUOTED PATH' | "QUOTED PATH") [:r|:g|:b|:a] [:invert]
 *
 * - NUMBER is a constant in [0, 1]. lo, hi, a, b and g are plain numbers (any finite value;
 *   g > 0, lo != hi, a != b).
 * - SIGNAL is an mb_signal name (ao, curvature, cavity, normal-variance, vertex-color.r, ...).
 *   On a smoothness channel "normal-variance" reads MB_SIG_FILTERED_SMOOTHNESS (the base
 *   smoothness with the spread folded in); elsewhere it is the spread itself.
 * - IMAGE is a path that contains '/' or ends in an image extension (.png .exr .tif .tiff .tga
 *   .jpg .jpeg .bmp .hdr .webp ...); write ./name for a file without one. Quoted paths are
 *   always images. :r :g :b :a take one channel; without one, a 1- or 2-channel image gives
 *   channel 0 and a colour image its Rec.709 luminance. Values are clamped to [0, 1].
 * - :invert is 1 - v, so the old "rough.png:invert" still reads as smoothness from roughness.
 * - A whole source that is not a call is one primary, so a top-level path may hold spaces,
 *   commas and colons ("maps:v2/ao.png"); inside a call, quote such paths.
 * - invert(x) = 1 - x; remap(x, lo, hi) = clamp((x - lo) / (hi - lo)); smoothstep(x, a, b) is
 *   Hermite 3t^2 - 2t^3 of t = clamp((x - a) / (b - a)); gamma(x, g) = x^g; min, max, mul as
 *   named. Results are clamped to [0, 1] (NaN -> 0). Sub-expressions of constants fold to one.
 */
typedef enum mb_source_op {
    MB_SRC_CONSTANT = 0,
    MB_SRC_SIGNAL,
    MB_SRC_IMAGE,
    MB_SRC_INVERT,
    MB_SRC_REMAP,
    MB_SRC_SMOOTHSTEP,
    MB_SRC_GAMMA,
    MB_SRC_MIN,
    MB_SRC_MAX,
    MB_SRC_MUL
} mb_source_op;

/* One step of an expression. Nodes are stored in evaluation order: operands come first. */
typedef struct mb_source_node {
    mb_source_op op;
    float value;        /* MB_SRC_CONSTANT */
    mb_signal signal;   /* MB_SRC_SIGNAL */
    int image;          /* MB_SRC_IMAGE: index into mb_source_expr.images */
    int args[2];        /* operand node indices (1 for the unary ops, 2 for min/max/mul) */
    float params[2];    /* remap lo, hi; smoothstep a, b; gamma g */
} mb_source_node;

typedef struct mb_source_image {
    char *path;         /* resolved against the parse options' base_dir when relative */
    int channel;        /* -1 automatic (see above), else 0..3 = r, g, b, a */
} mb_source_image;

typedef struct mb_source_expr {
    char *text;                 /* the source as written (report.json states it) */
    int node_count;
    mb_source_node *nodes;      /* the last node is the result */
    int image_count;
    mb_source_image *images;    /* distinct (path, channel) pairs read */
    mb_signal_set signals;      /* MB_SIGNAL_BIT of every signal read */
} mb_source_expr;

typedef struct mb_source_parse_options {
    int smoothness;             /* nonzero: the source fills a smoothness channel */
    int no_signals;             /* nonzero: constants and images only (maskbake pack) */
    const char *base_dir;       /* relative image paths resolve against it; NULL: as written */
} mb_source_parse_options;

/* Parses text into out (see the grammar above). Bad text is MB_ERR_USAGE with one line naming
 * the problem, "did you mean" for a misspelt signal or function name, and, when the text is
 * more than the bad token, "at column N of 'TEXT'"; *column (may be NULL) gets the 1-based
 * column (0 when the text parsed). Touches no file. On failure *out is zeroed. */
mb_result mb_source_parse(const char *text, const mb_source_parse_options *opts, mb_source_expr *out,
                          int *column, mb_error *err);

/* Sources built without text (their text is written in the grammar): a constant, a signal,
 * or one channel (or, with -1, the automatic value) of an image. */
mb_result mb_source_from_constant(float value, mb_source_expr *out, mb_error *err);
mb_result mb_source_from_signal(mb_signal signal, mb_source_expr *out, mb_error *err);
mb_result mb_source_from_image(const char *path, int channel, mb_source_expr *out, mb_error *err);

/* Deep copy. */
mb_result mb_source_copy(const mb_source_expr *src, mb_source_expr *dst, mb_error *err);

/* Wraps e in invert(), folding a constant. */
mb_result mb_source_invert(mb_source_expr *e, mb_error *err);

/* Nonzero when e reads no signal and no image; *value (may be NULL) gets the constant. */
int mb_source_is_constant(const mb_source_expr *e, float *value);

void mb_source_free(mb_source_expr *e);

/* The images a set of sources reads, decoded once per file at one size. */
typedef struct mb_source_plane {
    char *path;
    int channel;                /* as in mb_source_image */
    int file;                   /* index into files */
    float *plane;               /* width * height values in [0, 1]; NULL until decoded */
} mb_source_plane;

typedef struct mb_source_file {
    char *path;
    int width, height, channels, bits; /* as stored; bits 0 for half/float */
} mb_source_file;

typedef struct mb_source_image_set {
    int width, height;          /* the size every plane has */
    int plane_count;
    mb_source_plane *planes;
    int file_count;
    mb_source_file *files;
    int files_resized;          /* files resampled to width x height when decoded */
} mb_source_image_set;

typedef struct mb_source_image_options {
    int width, height;          /* the planes' size; 0: the first image's size */
    int resize;                 /* nonzero: resample images of another size (OIIO resize) and
                                   accept mixed integer bit depths; zero: both are MB_ERR_INPUT */
} mb_source_image_options;

/* Reads the headers of every image the sources read (each file once): a missing file, too
 * few channels, another size or another integer depth (without resize) is MB_ERR_INPUT naming
 * the file. Decodes nothing. *set is zeroed first and released with mb_source_images_free. */
mb_result mb_source_images_open(mb_source_image_set *set, const mb_source_expr *const *exprs,
                                int expr_count, const mb_source_image_options *opts, mb_error *err);

/* Decodes every file of an opened set once (only the channels used), resampling as opened. */
mb_result mb_source_images_decode(mb_source_image_set *set, mb_error *err);

void mb_source_images_free(mb_source_image_set *set);

/* What an expression is evaluated from: baked signal planes and decoded images, one size. */
typedef struct mb_source_inputs {
    int width, height;
    const float *signals[MB_SIG_COUNT];   /* width * height planes, NULL where not baked */
    const mb_source_image_set *images;    /* decoded at width x height, or NULL */
    int threads;                          /* files mb_outputs_write encodes at once; 0 or 1: one at
                                             a time (the bytes are the same either way) */
} mb_source_inputs;

/* MB_ERR_USAGE naming the first signal e reads that in lacks, or MB_ERR_INPUT naming an image
 * that is not decoded at in's size. */
mb_result mb_source_check_inputs(const mb_source_expr *e, const mb_source_inputs *in, mb_error *err);

/* Floats of scratch mb_source_eval_row needs for rows of this width. */
size_t mb_source_scratch_floats(const mb_source_expr *e, int width);

/* Evaluates row y of e into row (in->width floats). Inputs must pass mb_source_check_inputs
 * (a missing signal reads its neutral value, a missing image 0). */
void mb_source_eval_row(const mb_source_expr *e, const mb_source_inputs *in, int y, float *row,
                        float *scratch);

/* Evaluates every row into plane (width * height floats); checks the inputs first. */
mb_result mb_source_eval_plane(const mb_source_expr *e, const mb_source_inputs *in, float *plane,
                               mb_error *err);

/* ---------------------------------------------------------------- small shared helpers (core/) */

/* Monotonic seconds. */
double mb_seconds_now(void);

/* Peak resident set size of this process in bytes (0 if unknown). */
uint64_t mb_peak_rss_bytes(void);

/* Every file maskbake creates is created exclusively: nothing planted at its name (a file, a
 * symbolic link) is followed, truncated or written. A whole set of outputs in a folder goes
 * through an output set (maskbake/output.h), which also decides what may be replaced; these are
 * the single-file pieces beside it. */

/* Creates path itself exclusively (O_CREAT|O_EXCL|O_NOFOLLOW): fails (-1, MB_ERR_OUTPUT in
 * err) when anything, a dangling symbolic link included, is already there. For files that must
 * never replace one (a log). */
int mb_file_create_new(const char *path, mb_error *err);

/* Writes path whole through a new temporary file beside it (created exclusively, as above),
 * renamed onto path when write (which fills the stream) returns MB_OK and the stream had no
 * error; otherwise the temporary is removed and path is untouched. A stream error is
 * MB_ERR_OUTPUT "PATH: write failed: REASON"; write's own error is returned as it set it. */
mb_result mb_file_write_atomic(const char *path, mb_result (*write)(FILE *f, void *user, mb_error *err),
                               void *user, mb_error *err);

/* The name in names[0..count) closest to word by edit distance (Levenshtein with adjacent
 * transpositions, ASCII case ignored) when it is close enough to be a likely misspelling (at
 * most 1 edit for words under 5 characters, 2 up to 8, else 3, and fewer than the word's
 * length), else NULL. The one "did you mean" rule: the library's own parse errors use it
 * (mb_source_parse), and so does the command for its option, key and output names. */
const char *mb_closest_name(const char *word, const char *const *names, size_t count);

/* The name in names[0..count) closest to word by that edit distance (the first of equals) when
 * it is at most max_edits edits away, else NULL: mb_closest_name with a limit of the caller's. */
const char *mb_closest_name_within(const char *word, const char *const *names, size_t count, size_t max_edits);

#ifdef __cplusplus
}
#endif

#endif /* MASKBAKE_H */
