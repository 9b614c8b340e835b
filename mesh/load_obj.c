/* load_obj.c - Wavefront OBJ (+ MTL) straight into mb_mesh.
 *
 * Read: v x y z [w] and v x y z r g b (vertex colours), vt u [v [w]], vn x y z, f with corners
 * v, v/t, v//n, v/t/n (1-based or negative = relative to the last element defined before the
 * line; forward references are allowed), polygons fan-triangulated, usemtl and mtllib.
 * ZBrush polypaint: comment lines "#MRGB " + 8 hex digits a vertex (MMRRGGBB: mask, red,
 * green, blue; up to 64 vertices a line) give the vertices' colours in vertex order; the mask MM
 * becomes alpha (FF = 1). Everything else (s, l, p, vp, other comments) is skipped; free-form
 * geometry (curv, curv2, surf), which has surface the skipping loses, is named in a warning (its
 * first line, how many statements). A UTF-8
 * byte-order mark is skipped; UTF-16 or UTF-32 text is MB_ERR_INPUT naming the encoding.
 *
 * The mapped file is cut at line starts into parts (one per thread, more for large files); each
 * part is parsed on its own into its own arrays (relative indices are stored relative to the
 * part), and the parts are then joined in file order, so the mesh is the same bits for any
 * thread count and the first error in file order is the one reported.
 *
 * Normals: mb_mesh has one normal per vertex, so where the corners of one position name normals
 * of different values (hard edges), the vertex is split: the first normal seen keeps the file's
 * vertex, every other (vertex, vn) pair gets a new vertex appended after the file's, in corner
 * order. UVs are per corner and never split anything. A face without vn leaves its corners on
 * the file's vertex; vertices no corner gave a normal get zero, which mb_mesh_load replaces by a
 * smooth normal.
 *
 * Materials: one mb_material per name used by usemtl, in order of first use, filled from the
 * mtllib files (relative to the OBJ's folder): Kd -> base_color rgb, d (or 1 - Tr) -> alpha,
 * the PBR extension's Pm -> metallic and Pr -> roughness; map_Kd (sRGB), map_Pr and map_Pm (linear,
 * the first channel, or -imfchan's) -> the textures those factors are multiplied by; norm (RGB, linear, -bm its
 * scale) -> the normal map (map_Bump and bump, height maps, are not read; a load that reads
 * textures warns of the first, since Blender exports normal maps there). Without Pm an OBJ material is a
 * dielectric (metallic 0); without Pr roughness is 1. Triangles before the first usemtl get a
 * material "default". An mtllib file that is missing or empty is skipped (the geometry is still
 * good; a file with usemtl is warned of it); a malformed one is an error naming its own file and
 * line. Where mtllib files were named and every one was read, a usemtl naming a material none
 * defines is warned of (its first line): it reads as the default material.
 *
 * Parts: `o NAME` and `g NAME` both start a part (the rest of the line, trimmed, is its name:
 * `g a b` is the part "a b"); the last one before a face names its part. Parts are numbered in
 * order of first use, a name used twice being one part; faces before the first `o` or `g` are in
 * the part "". A file with neither statement has no parts (triangle_parts NULL). */
#define _POSIX_C_SOURCE 200809L
#include "mesh/mesh_format.h"
#include "mesh/reader.h"
#include "mesh/references.h"

#include <limits.h>
#include <math.h>
#include <omp.h>
#include <stdarg.h>
#include <stdio.h>
#include <unistd.h>

/* A corner's index as stored while chunks are parsed: absolute (0-based) below OBJ_RELATIVE,
 * otherwise OBJ_RELATIVE | (index within the chunk + OBJ_BIAS), resolved once the number of
 * elements before each chunk is known. */
#define OBJ_ABSENT 0xFFFFFFFFu
#define OBJ_RELATIVE 0x80000000u
#define OBJ_BIAS (1u << 30)

/* Chunks smaller than this are not worth a thread. */
#define OBJ_MIN_CHUNK ((size_t)64 << 10)
/* Large files are cut into parts of about this size even with few threads: each part's corner
 * arrays are freed as soon as that part is resolved into the mesh, so the parsed corners and
 * the finished index and UV arrays never all exist at once. */
#define OBJ_PART ((size_t)32 << 20)
/* Parsed text is handed back to the kernel in steps of this size (see mb_mapped_file_done). */
#define OBJ_RELEASE_STEP ((size_t)16 << 20)

typedef struct obj_use {
    uint64_t triangle; /* first triangle (within the chunk) of the material */
    size_t name;       /* offset of its NUL-terminated name in the chunk's names */
    uint64_t line;     /* the statement's line within the chunk */
} obj_use;

typedef struct obj_chunk {
    const char *begin, *end;
    uint64_t lines;
    mb_grow v;        /* double x 3 */
    mb_grow colors;   /* float x 3, one per v once any v of the chunk had a colour */
    mb_grow mrgb;     /* uint32 MMRRGGBB per polypaint entry, in file order (#MRGB lines) */
    mb_grow vt;       /* float x 2 */
    mb_grow vn;       /* float x 3 */
    mb_grow cv, ct, cn; /* uint32 per triangle corner: v, vt, vn (OBJ_ABSENT: none) */
    mb_grow polygon;  /* uint32 x 3 per corner of the face being read */
    mb_grow uses;     /* obj_use of usemtl */
    mb_grow part_uses; /* obj_use of o and g */
    mb_grow names;    /* char: the names of both */
    mb_grow libs;     /* char: NUL-terminated mtllib names */
    size_t polygons_split;
    int has_colors, any_t, any_n;
    int skip_uvs;     /* vt lines only counted (vt_skipped), face corners' vt indices not kept */
    size_t vt_skipped;
    size_t freeform;       /* curv, curv2 and surf statements (not read) */
    uint64_t freeform_line; /* the first one's line within the chunk */
    /* the first error: line within the chunk and message (without the path) */
    mb_result error;
    uint64_t error_line;
    char message[320];
} obj_chunk;

typedef enum obj_kind { OBJ_OTHER, OBJ_V, OBJ_VT, OBJ_VN, OBJ_F, OBJ_USEMTL, OBJ_MTLLIB, OBJ_MRGB, OBJ_OBJECT } obj_kind;

static const char *skip_blank(const char *p, const char *eol)
{
    while (p < eol && mb_is_blank(*p))
        ++p;
    return p;
}

/* What the line at p (its first non-blank character) is; *p moves past the keyword. */
static obj_kind obj_classify(const char **pp, const char *eol)
{
    const char *p = *pp;
    size_t n = (size_t)(eol - p);
    obj_kind kind = OBJ_OTHER;
    size_t len = 0;
    if (n >= 2 && p[0] == 'v') {
        if (mb_is_blank(p[1]))
            kind = OBJ_V, len = 1;
        else if (n >= 3 && mb_is_blank(p[2]) && (p[1] == 't' || p[1] == 'n'))
            kind = p[1] == 't' ? OBJ_VT : OBJ_VN, len = 2;
    } else if (n >= 2 && p[0] == 'f' && mb_is_blank(p[1])) {
        kind = OBJ_F, len = 1;
    } else if (n >= 1 && (p[0] == 'o' || p[0] == 'g') && (n == 1 || mb_is_blank(p[1]))) {
        kind = OBJ_OBJECT, len = 1;
    } else if (n >= 7 && !memcmp(p, "usemtl", 6) && mb_is_blank(p[6])) {
        kind = OBJ_USEMTL, len = 6;
    } else if (n >= 7 && !memcmp(p, "mtllib", 6) && mb_is_blank(p[6])) {
        kind = OBJ_MTLLIB, len = 6;
    } else if (n >= 6 && !memcmp(p, "#MRGB", 5) && mb_is_blank(p[5])) {
        kind = OBJ_MRGB, len = 5;
    }
    *pp = p + len;
    return kind;
}

static void chunk_fail(obj_chunk *c, uint64_t line, mb_result code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

static void chunk_fail(obj_chunk *c, uint64_t line, mb_result code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(c->message, sizeof c->message, fmt, ap);
    va_end(ap);
    c->error = code;
    c->error_line = line;
}

/* Reads up to max numbers of the rest of a line into x; returns how many, or -1 (error set)
 * when a token is not a finite number or there are more than max. */
static int read_numbers(obj_chunk *c, const char *p, const char *eol, locale_t loc, double *x, int max,
                        uint64_t line, const char *what)
{
    int n = 0;
    for (;;) {
        p = skip_blank(p, eol);
        if (p == eol)
            return n;
        const char *q = n < max ? mb_parse_double(p, eol, loc, &x[n]) : NULL;
        if (n == max) {
            chunk_fail(c, line, MB_ERR_INPUT, "%s has more than %d values", what, max);
            return -1;
        }
        if (!q || (q < eol && !mb_is_blank(*q))) {
            const char *t = p;
            while (t < eol && !mb_is_blank(*t))
                ++t;
            chunk_fail(c, line, MB_ERR_INPUT, "%s value '%.*s' is not a number", what,
                       (int)(t - p < 40 ? t - p : 40), p);
            return -1;
        }
        if (!isfinite(x[n])) {
            chunk_fail(c, line, MB_ERR_INPUT, "%s value '%.*s' is not a finite number", what,
                       (int)(q - p < 40 ? q - p : 40), p);
            return -1;
        }
        ++n;
        p = q;
    }
}

/* Stores a face-corner index as read (value != 0) for an element list of local_count entries
 * so far; 0 when it cannot be represented. */
static int obj_encode(long long value, size_t local_count, uint32_t *out)
{
    if (value > 0) {
        if (value - 1 >= (long long)OBJ_RELATIVE - 1)
            return 0;
        *out = (uint32_t)(value - 1);
        return 1;
    }
    long long rel = (long long)local_count + value;
    if (rel < -(long long)OBJ_BIAS || rel >= (long long)OBJ_BIAS - 1)
        return 0;
    *out = OBJ_RELATIVE | (uint32_t)(rel + (long long)OBJ_BIAS);
    return 1;
}

/* The absolute 0-based index of a stored corner index of a chunk whose list starts at base. */
static long long obj_decode(uint32_t s, size_t base)
{
    return s < OBJ_RELATIVE ? (long long)s : (long long)base + (long long)(s & ~OBJ_RELATIVE) - (long long)OBJ_BIAS;
}

static int push_string(mb_grow *g, const char *p, const char *e)
{
    while (e > p && mb_is_blank(e[-1]))
        --e;
    size_t n = (size_t)(e - p);
    char *d = mb_grow_push(g, 1, n + 1);
    if (!d)
        return 0;
    memcpy(d, p, n);
    d[n] = '\0';
    return 1;
}

/* n RGB colours of white. */
static void fill_white(void *p, size_t n)
{
    float *f = p;
    for (size_t i = 0; i < 3 * n; ++i)
        f[i] = 1.0f;
}

/* One face line: corners into c->polygon, then its fan into the corner arrays. */
static void parse_face(obj_chunk *c, const char *p, const char *eol, uint64_t line)
{
    c->polygon.size = 0;
    int form = -1;
    for (;;) {
        p = skip_blank(p, eol);
        if (p == eol)
            break;
        const char *t = p;
        uint32_t idx[3] = {OBJ_ABSENT, OBJ_ABSENT, OBJ_ABSENT};
        size_t counts[3] = {c->v.size, c->skip_uvs ? c->vt_skipped : c->vt.size, c->vn.size};
        int ok = 1, have = 0;
        for (int k = 0; k < 3 && ok; ++k) {
            if (k > 0) {
                if (p == eol || *p != '/')
                    break;
                ++p;
            }
            if (p == eol || mb_is_blank(*p) || *p == '/') {
                ok = k > 0; /* "v", "v/", "v//n": only the vertex is required */
                continue;
            }
            long long value;
            const char *q = mb_parse_int(p, eol, &value);
            if (!q || value == 0) {
                ok = 0;
                break;
            }
            if (!obj_encode(value, counts[k], &idx[k])) {
                chunk_fail(c, line, MB_ERR_INPUT, "face index %lld is too large", value);
                return;
            }
            have |= 1 << k;
            p = q;
        }
        if (ok && p < eol && !mb_is_blank(*p))
            ok = 0;
        if (!ok) {
            while (p < eol && !mb_is_blank(*p))
                ++p;
            chunk_fail(c, line, MB_ERR_INPUT, "face corner '%.*s' is malformed (expected v, v/t, v//n or v/t/n)",
                       (int)(p - t < 40 ? p - t : 40), t);
            return;
        }
        if (form < 0)
            form = have;
        else if (form != have) {
            chunk_fail(c, line, MB_ERR_INPUT, "face corners mix forms (some name a texture coordinate or "
                                              "normal, others do not)");
            return;
        }
        uint32_t *d = mb_grow_push(&c->polygon, 3 * sizeof(uint32_t), 1);
        if (!d) {
            chunk_fail(c, line, MB_ERR_NOMEM, "out of memory");
            return;
        }
        memcpy(d, idx, sizeof idx);
    }
    size_t k = c->polygon.size;
    if (k < 3) /* points and lines written as faces: nothing to bake */
        return;
    size_t tris = k - 2;
    uint32_t *cv = mb_grow_push(&c->cv, sizeof(uint32_t), 3 * tris);
    uint32_t *ct = c->skip_uvs ? NULL : mb_grow_push(&c->ct, sizeof(uint32_t), 3 * tris);
    uint32_t *cn = mb_grow_push(&c->cn, sizeof(uint32_t), 3 * tris);
    if (!cv || (!ct && !c->skip_uvs) || !cn) {
        chunk_fail(c, line, MB_ERR_NOMEM, "out of memory");
        return;
    }
    const uint32_t *poly = c->polygon.data;
    for (size_t i = 0; i < tris; ++i) {
        const size_t corner[3] = {0, i + 1, i + 2};
        for (int j = 0; j < 3; ++j) {
            const uint32_t *src = poly + 3 * corner[j];
            cv[3 * i + j] = src[0];
            if (ct)
                ct[3 * i + j] = src[1];
            cn[3 * i + j] = src[2];
        }
    }
    c->polygons_split += k > 3;
    c->any_t |= (form & 2) != 0 && !c->skip_uvs;
    c->any_n |= (form & 4) != 0;
}

static int hex_digit(char ch)
{
    return ch >= '0' && ch <= '9' ? ch - '0' : ch >= 'a' && ch <= 'f' ? ch - 'a' + 10 : ch >= 'A' && ch <= 'F' ? ch - 'A' + 10 : -1;
}

/* A "#MRGB" line's entries (p after the keyword): 8 hex digits each, MMRRGGBB, pushed in order. */
static void parse_mrgb(obj_chunk *c, const char *p, const char *eol, uint64_t line)
{
    p = skip_blank(p, eol);
    const char *stop = eol;
    while (stop > p && mb_is_blank(stop[-1]))
        --stop;
    if ((stop - p) % 8) {
        chunk_fail(c, line, MB_ERR_INPUT, "ZBrush polypaint (#MRGB) has %d hex digits, not 8 a vertex (MMRRGGBB)",
                   (int)(stop - p));
        return;
    }
    const size_t count = (size_t)(stop - p) / 8;
    uint32_t *out = count ? mb_grow_push(&c->mrgb, sizeof(uint32_t), count) : NULL;
    if (count && !out) {
        chunk_fail(c, line, MB_ERR_NOMEM, "out of memory");
        return;
    }
    for (size_t i = 0; i < count; ++i) {
        uint32_t value = 0;
        for (int k = 0; k < 8; ++k) {
            const int d = hex_digit(p[8 * i + (size_t)k]);
            if (d < 0) {
                chunk_fail(c, line, MB_ERR_INPUT, "ZBrush polypaint (#MRGB) entry %zu: '%.8s' is not 8 hex digits",
                           i + 1, p + 8 * i);
                return;
            }
            value = value << 4 | (uint32_t)d;
        }
        out[i] = value;
    }
}

static void parse_chunk(obj_chunk *c, const mb_mapped_file *file, locale_t loc)
{
    const char *p = c->begin, *end = c->end, *released = c->begin;
    uint64_t line = 0;
    while (p < end && c->error == MB_OK) {
        ++line;
        const char *eol = memchr(p, '\n', (size_t)(end - p));
        if (!eol)
            eol = end;
        p = skip_blank(p, eol);
        if (p < eol) {
            obj_kind kind = obj_classify(&p, eol);
            double x[7];
            int n;
            switch (kind) {
            case OBJ_V: {
                n = read_numbers(c, p, eol, loc, x, 7, line, "vertex");
                if (n < 0)
                    break;
                if (n != 3 && n != 4 && n != 6) {
                    chunk_fail(c, line, MB_ERR_INPUT, "vertex has %d values (expected x y z, x y z w or x y z r g b)", n);
                    break;
                }
                double *d = mb_grow_push(&c->v, 3 * sizeof(double), 1);
                if (!d) {
                    chunk_fail(c, line, MB_ERR_NOMEM, "out of memory");
                    break;
                }
                memcpy(d, x, 3 * sizeof(double));
                if (n == 6 && !c->has_colors) { /* earlier vertices of the chunk are white */
                    c->has_colors = 1;
                    if (c->v.size > 1) {
                        float *w = mb_grow_push(&c->colors, 3 * sizeof(float), c->v.size - 1);
                        if (!w) {
                            chunk_fail(c, line, MB_ERR_NOMEM, "out of memory");
                            break;
                        }
                        fill_white(w, c->v.size - 1);
                    }
                }
                if (c->has_colors) {
                    float *col = mb_grow_push(&c->colors, 3 * sizeof(float), 1);
                    if (!col) {
                        chunk_fail(c, line, MB_ERR_NOMEM, "out of memory");
                        break;
                    }
                    for (int k = 0; k < 3; ++k)
                        col[k] = n == 6 ? (float)x[3 + k] : 1.0f;
                }
                break;
            }
            case OBJ_VT: {
                if (c->skip_uvs) {
                    c->vt_skipped++;
                    break;
                }
                n = read_numbers(c, p, eol, loc, x, 3, line, "texture coordinate");
                if (n < 0)
                    break;
                if (n == 0) {
                    chunk_fail(c, line, MB_ERR_INPUT, "texture coordinate without values");
                    break;
                }
                float *d = mb_grow_push(&c->vt, 2 * sizeof(float), 1);
                if (!d) {
                    chunk_fail(c, line, MB_ERR_NOMEM, "out of memory");
                    break;
                }
                d[0] = (float)x[0];
                d[1] = n > 1 ? (float)x[1] : 0.0f;
                break;
            }
            case OBJ_VN: {
                n = read_numbers(c, p, eol, loc, x, 3, line, "normal");
                if (n < 0)
                    break;
                if (n != 3) {
                    chunk_fail(c, line, MB_ERR_INPUT, "normal has %d values (expected 3)", n);
                    break;
                }
                float *d = mb_grow_push(&c->vn, 3 * sizeof(float), 1);
                if (!d) {
                    chunk_fail(c, line, MB_ERR_NOMEM, "out of memory");
                    break;
                }
                for (int k = 0; k < 3; ++k)
                    d[k] = (float)x[k];
                break;
            }
            case OBJ_F:
                parse_face(c, p, eol, line);
                break;
            case OBJ_USEMTL:
            case OBJ_OBJECT: {
                p = skip_blank(p, eol);
                obj_use *u = mb_grow_push(kind == OBJ_OBJECT ? &c->part_uses : &c->uses, sizeof(obj_use), 1);
                if (!u) {
                    chunk_fail(c, line, MB_ERR_NOMEM, "out of memory");
                    break;
                }
                u->triangle = c->cv.size / 3;
                u->name = c->names.size;
                u->line = line;
                if (!push_string(&c->names, p, eol))
                    chunk_fail(c, line, MB_ERR_NOMEM, "out of memory");
                break;
            }
            case OBJ_MTLLIB:
                if (!push_string(&c->libs, skip_blank(p, eol), eol))
                    chunk_fail(c, line, MB_ERR_NOMEM, "out of memory");
                break;
            case OBJ_MRGB:
                parse_mrgb(c, p, eol, line);
                break;
            case OBJ_OTHER: {
                size_t n = (size_t)(eol - p);
                if ((n >= 5 && !memcmp(p, "curv", 4) && mb_is_blank(p[4])) ||
                    (n >= 6 && !memcmp(p, "curv2", 5) && mb_is_blank(p[5])) ||
                    (n >= 5 && !memcmp(p, "surf", 4) && mb_is_blank(p[4])))
                    if (!c->freeform++)
                        c->freeform_line = line;
                break;
            }
            }
        }
        p = eol + 1;
        if ((size_t)(p - released) >= OBJ_RELEASE_STEP && p <= end) {
            mb_mapped_file_done(file, (size_t)(released - file->data), (size_t)(p - file->data));
            released = p;
        }
    }
    mb_mapped_file_done(file, (size_t)(released - file->data), (size_t)(end - file->data));
    c->lines = line;
}

/* Line (within [begin, end)) of the face that produced triangle `target` of that text. */
static uint64_t line_of_triangle(const char *begin, const char *end, uint64_t target)
{
    uint64_t line = 0, tris = 0;
    for (const char *p = begin; p < end;) {
        ++line;
        const char *eol = memchr(p, '\n', (size_t)(end - p));
        if (!eol)
            eol = end;
        p = skip_blank(p, eol);
        if (p < eol && obj_classify(&p, eol) == OBJ_F) {
            uint64_t corners = 0;
            for (;;) {
                p = skip_blank(p, eol);
                if (p == eol)
                    break;
                ++corners;
                while (p < eol && !mb_is_blank(*p))
                    ++p;
            }
            tris += corners >= 3 ? corners - 2 : 0;
            if (tris > target)
                return line;
        }
        p = eol + 1;
    }
    return line;
}

static void chunk_free(obj_chunk *c)
{
    mb_grow *all[] = {&c->v,  &c->colors,  &c->mrgb, &c->vt,    &c->vn,  &c->cv,
                      &c->ct, &c->cn, &c->polygon, &c->uses, &c->part_uses, &c->names, &c->libs};
    for (size_t i = 0; i < sizeof all / sizeof all[0]; ++i)
        mb_grow_free(all[i]);
}

/* Joins one array of every chunk into the first chunk's allocation (so the largest copy, of
 * chunk 0, never happens) and frees the chunks' arrays. When has is given, chunks for which it
 * is false lack the array and contribute vertices[k] elements made by fill instead. */
static void *join(obj_chunk *chunks, size_t n, size_t offset, size_t elem, size_t total, int (*has)(const obj_chunk *),
                  void (*fill)(void *, size_t), const size_t *vertices)
{
    mb_grow *first = (mb_grow *)((char *)&chunks[0] + offset);
    mb_grow all = *first;
    memset(first, 0, sizeof *first);
    int filled0 = has && !has(&chunks[0]);
    if (filled0)
        mb_grow_free(&all);
    if (!mb_grow_reserve(&all, elem, total ? total : 1)) {
        mb_grow_free(&all);
        return NULL;
    }
    for (size_t k = filled0 ? 0 : 1; k < n; ++k) {
        mb_grow *g = (mb_grow *)((char *)&chunks[k] + offset);
        if (has && !has(&chunks[k])) {
            fill((char *)all.data + all.size * elem, vertices[k]);
            all.size += vertices[k];
        } else if (g->size) {
            memcpy((char *)all.data + all.size * elem, g->data, g->size * elem);
            all.size += g->size;
        }
        mb_grow_free(g);
    }
    return mb_grow_take(&all, elem);
}

static int chunk_has_colors(const obj_chunk *c) { return c->has_colors; }

/* ZBrush polypaint: the #MRGB entries of every chunk, in file order, colour vertices 0, 1, ...
 * (RGB from RRGGBB, alpha from the mask MM); they replace any "v x y z r g b" colours. More
 * entries than vertices is MB_ERR_INPUT; vertices past the last entry stay white. */
static mb_result apply_polypaint(mb_mesh *m, obj_chunk *chunks, size_t nchunks, const char *path, mb_error *err)
{
    size_t entries = 0;
    for (size_t k = 0; k < nchunks; ++k)
        entries += chunks[k].mrgb.size;
    if (!entries)
        return MB_OK;
    if (entries > m->vertex_count)
        return mb_error_set(err, MB_ERR_INPUT, "%s: %zu ZBrush polypaint (#MRGB) entries for %zu vertices", path,
                            entries, m->vertex_count);
    if (!m->colors) {
        if (!(m->colors = malloc((m->vertex_count ? m->vertex_count : 1) * 4 * sizeof(float))))
            return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for vertex colours", path);
        for (size_t i = 0; i < 4 * m->vertex_count; ++i)
            m->colors[i] = 1.0f;
    }
    size_t v = 0;
    for (size_t k = 0; k < nchunks; ++k) {
        const uint32_t *e = chunks[k].mrgb.data;
        for (size_t i = 0; i < chunks[k].mrgb.size; ++i, ++v) {
            float *c = m->colors + 4 * v;
            c[0] = (float)(e[i] >> 16 & 0xFF) / 255.0f;
            c[1] = (float)(e[i] >> 8 & 0xFF) / 255.0f;
            c[2] = (float)(e[i] & 0xFF) / 255.0f;
            c[3] = (float)(e[i] >> 24 & 0xFF) / 255.0f;
        }
        mb_grow_free(&chunks[k].mrgb);
    }
    return MB_OK;
}

/* ------------------------------------------------------------------ normals and splits */

/* (vertex, vn) -> split vertex, open addressing. */
typedef struct split_table {
    uint64_t *keys; /* UINT64_MAX: empty */
    uint32_t *ids;
    size_t cap, used;
} split_table;

static uint64_t mix64(uint64_t k)
{
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdull;
    k ^= k >> 33;
    k *= 0xc4ceb9fe1a85ec53ull;
    return k ^ (k >> 33);
}

static int split_grow(split_table *t)
{
    size_t cap = t->cap ? 2 * t->cap : 1024;
    uint64_t *keys = malloc(cap * sizeof *keys);
    uint32_t *ids = malloc(cap * sizeof *ids);
    if (!keys || !ids) {
        free(keys);
        free(ids);
        return 0;
    }
    memset(keys, 0xff, cap * sizeof *keys);
    for (size_t i = 0; i < t->cap; ++i)
        if (t->keys[i] != UINT64_MAX) {
            size_t s = (size_t)mix64(t->keys[i]) & (cap - 1);
            while (keys[s] != UINT64_MAX)
                s = (s + 1) & (cap - 1);
            keys[s] = t->keys[i];
            ids[s] = t->ids[i];
        }
    free(t->keys);
    free(t->ids);
    t->keys = keys;
    t->ids = ids;
    t->cap = cap;
    return 1;
}

/* The slot of key, inserting it with id next_id when absent (*inserted tells). -1: no memory. */
static long long split_find(split_table *t, uint64_t key, uint32_t next_id, int *inserted)
{
    if (2 * (t->used + 1) > t->cap && !split_grow(t))
        return -1;
    size_t s = (size_t)mix64(key) & (t->cap - 1);
    while (t->keys[s] != UINT64_MAX && t->keys[s] != key)
        s = (s + 1) & (t->cap - 1);
    *inserted = t->keys[s] == UINT64_MAX;
    if (*inserted) {
        t->keys[s] = key;
        t->ids[s] = next_id;
        ++t->used;
    }
    return (long long)s;
}

static int same_normal(const float *vn, uint32_t a, uint32_t b)
{
    return a == b || !memcmp(vn + 3 * (size_t)a, vn + 3 * (size_t)b, 3 * sizeof(float));
}

/* Does every triangle carry one normal on all three corners (a flat-shaded export)? */
static int faces_are_flat(const obj_chunk *chunks, size_t nchunks, const float *vn)
{
    for (size_t k = 0; k < nchunks; ++k) {
        const uint32_t *corner_n = chunks[k].cn.data; /* a chunk holds whole faces */
        for (size_t i = 0; i + 2 < chunks[k].cn.size; i += 3) {
            const uint32_t n = corner_n[i];
            if (n == OBJ_ABSENT || corner_n[i + 1] == OBJ_ABSENT || corner_n[i + 2] == OBJ_ABSENT ||
                !same_normal(vn, n, corner_n[i + 1]) || !same_normal(vn, n, corner_n[i + 2]))
                return 0;
        }
    }
    return 1;
}

/* The flat-shaded case of assign_normals: the file's vertices stay whole and each triangle gets
 * its corners' one normal in m->face_normals. Frees the chunks' cn arrays. */
static mb_result assign_face_normals(mb_mesh *m, obj_chunk *chunks, size_t nchunks, const float *vn, const char *path,
                                     mb_error *err)
{
    float *fn = malloc((m->triangle_count ? m->triangle_count : 1) * 3 * sizeof *fn);
    if (!fn)
        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for %zu face normals", path, m->triangle_count);
    size_t t = 0;
    for (size_t k = 0; k < nchunks; ++k) {
        const uint32_t *corner_n = chunks[k].cn.data;
        for (size_t i = 0; i + 2 < chunks[k].cn.size; i += 3, ++t)
            memcpy(fn + 3 * t, vn + 3 * (size_t)corner_n[i], 3 * sizeof(float));
        mb_grow_free(&chunks[k].cn);
    }
    m->face_normals = fn;
    return MB_OK;
}

/* Gives every corner's vertex the corner's normal, splitting vertices as the file comment says.
 * The chunks' cn arrays hold absolute vn indices (OBJ_ABSENT: none), in corner order; each is
 * freed once walked. Fills m->normals and appends the split vertices (positions, colours). */
static mb_result assign_normals(mb_mesh *m, obj_chunk *chunks, size_t nchunks, const float *vn, const char *path,
                                mb_error *err)
{
    const size_t nv = m->vertex_count;
    uint32_t *first = malloc((nv ? nv : 1) * sizeof *first);
    mb_grow source = {0}, normal_of = {0}; /* per split vertex: file vertex and vn */
    split_table table = {0};
    mb_result r = MB_OK;
    if (!first)
        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory assigning normals", path);
    memset(first, 0xff, (nv ? nv : 1) * sizeof *first);
    size_t c = 0; /* corner of the mesh */
    for (size_t k = 0; k < nchunks && r == MB_OK; ++k) {
        const uint32_t *corner_n = chunks[k].cn.data;
        for (size_t i = 0; i < chunks[k].cn.size && r == MB_OK; ++i, ++c) {
            uint32_t n = corner_n[i], v = m->indices[c];
            if (n == OBJ_ABSENT)
                continue;
            if (first[v] == OBJ_ABSENT) {
                first[v] = n;
                continue;
            }
            if (same_normal(vn, first[v], n))
                continue;
            if (nv + source.size >= UINT32_MAX) {
                r = mb_error_set(err, MB_ERR_INPUT, "%s: splitting vertices at hard edges exceeds 2^32 vertices", path);
                break;
            }
            int inserted;
            long long s = split_find(&table, (uint64_t)v << 32 | n, (uint32_t)(nv + source.size), &inserted);
            if (s < 0) {
                r = mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory splitting vertices", path);
                break;
            }
            if (inserted) {
                uint32_t *a = mb_grow_push(&source, sizeof(uint32_t), 1);
                uint32_t *b = mb_grow_push(&normal_of, sizeof(uint32_t), 1);
                if (!a || !b) {
                    r = mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory splitting vertices", path);
                    break;
                }
                *a = v;
                *b = n;
            }
            m->indices[c] = table.ids[s];
        }
        mb_grow_free(&chunks[k].cn);
    }
    free(table.keys);
    free(table.ids);
    size_t total = nv + source.size;
    if (r == MB_OK) {
        double *pos = realloc(m->positions, (total ? total : 1) * 3 * sizeof(double));
        float *col = m->colors ? realloc(m->colors, (total ? total : 1) * 4 * sizeof(float)) : NULL;
        float *nrm = malloc((total ? total : 1) * 3 * sizeof(float));
        if (pos)
            m->positions = pos;
        if (col)
            m->colors = col;
        if (!pos || (m->colors && !col) || !nrm) {
            free(nrm);
            r = mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory splitting vertices", path);
        } else {
            const uint32_t *src = source.data, *sn = normal_of.data;
            for (size_t i = 0; i < source.size; ++i) {
                memcpy(m->positions + 3 * (nv + i), m->positions + 3 * (size_t)src[i], 3 * sizeof(double));
                if (m->colors)
                    memcpy(m->colors + 4 * (nv + i), m->colors + 4 * (size_t)src[i], 4 * sizeof(float));
                memcpy(nrm + 3 * (nv + i), vn + 3 * (size_t)sn[i], 3 * sizeof(float));
            }
            for (size_t v = 0; v < nv; ++v) {
                if (first[v] == OBJ_ABSENT)
                    nrm[3 * v] = nrm[3 * v + 1] = nrm[3 * v + 2] = 0.0f;
                else
                    memcpy(nrm + 3 * v, vn + 3 * (size_t)first[v], 3 * sizeof(float));
            }
            m->normals = nrm;
            m->vertex_count = total;
        }
    }
    free(first);
    mb_grow_free(&source);
    mb_grow_free(&normal_of);
    return r;
}

/* ------------------------------------------------------------------ materials */

/* The maps a material's factors are multiplied by (map_Kd, map_Pr, map_Pm) and its normal map
 * (norm; map_Bump and bump are height maps, which are not read). */
enum { MTL_MAP_KD, MTL_MAP_PR, MTL_MAP_PM, MTL_MAP_NORM, MTL_MAPS };

typedef struct mtl_entry {
    char *name;
    mb_material material;
    char *maps[MTL_MAPS]; /* resolved image paths (the mesh's texture_files), or NULL */
    int pm_given;         /* a Pm statement set the metallic factor (else a map_Pm's factor is 1) */
} mtl_entry;

/* The material's texture reference of map slot k. */
static mb_texture_ref *mtl_map_ref(mb_material *m, int k)
{
    return k == MTL_MAP_KD   ? &m->base_color_texture
           : k == MTL_MAP_PR ? &m->roughness_texture
           : k == MTL_MAP_PM ? &m->metallic_texture
                             : &m->normal_texture;
}

/* A map_Kd, map_Pr, map_Pm or norm statement (the line [key, stop)) into e: the file resolved
 * against the .mtl's folder as its references are listed (mesh/references.h), -o / -s as
 * the UV transform (in glTF's v-down convention), -clamp on, -imfchan (norm: RGB, -bm its
 * scale). Other statements are left alone. */
static mb_result mtl_map_statement(const char *key, const char *stop, const char *mtl_path, mtl_entry *e,
                                   mb_error *err)
{
    static const char *const names[MTL_MAPS] = {"map_Kd", "map_Pr", "map_Pm", "norm"};
    mb_mtl_map map;
    if (!mb_mtl_map_parse(key, (size_t)(stop - key), &map))
        return MB_OK;
    int k = 0;
    while (k < MTL_MAPS && strcmp(map.statement, names[k]))
        ++k;
    if (k == MTL_MAPS || !*map.name)
        return MB_OK;
    char dir[PATH_MAX], path[PATH_MAX];
    mb_reference_dir(mtl_path, dir);
    if (!mb_reference_join(dir, map.name, path))
        return mb_error_set(err, MB_ERR_INPUT, "%s: %s %s: the path is too long", mtl_path, names[k], map.name);
    if (strchr(map.name, '\\') && access(path, F_OK) != 0) /* a Windows exporter's backslashes */
        for (char *c = path + strlen(dir); *c; ++c)
            if (*c == '\\')
                *c = '/';
    free(e->maps[k]);
    if (!(e->maps[k] = strdup(path)))
        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory", mtl_path);
    mb_texture_ref *ref = mtl_map_ref(&e->material, k);
    *ref = (mb_texture_ref){.channel = k == MTL_MAP_KD || k == MTL_MAP_NORM ? 0 : map.channel, .srgb = k == MTL_MAP_KD};
    if (k == MTL_MAP_NORM) {
        ref->unit_vectors = 1;
        e->material.normal_scale = (float)map.bump_multiplier;
    }
    ref->wrap_s = ref->wrap_t = map.clamp ? MB_WRAP_CLAMP : MB_WRAP_REPEAT;
    /* OBJ's v runs up and the mesh's down (v' = 1 - v): u' = s u + o, v' = s v + 1 - s - o. */
    const float t[6] = {(float)map.scale[0], 0, (float)map.offset[0], 0, (float)map.scale[1],
                        (float)(1.0 - map.scale[1] - map.offset[1])};
    memcpy(ref->transform, t, sizeof t);
    ref->has_transform = map.scale[0] != 1 || map.scale[1] != 1 || map.offset[0] != 0 || map.offset[1] != 0;
    if (!ref->has_transform)
        memcpy(ref->transform, (const float[6]){1, 0, 0, 0, 1, 0}, sizeof t);
    return MB_OK;
}

static mb_material obj_default_material(const char *name)
{
    mb_material m;
    memset(&m, 0, sizeof m);
    snprintf(m.name, sizeof m.name, "%s", name);
    for (int k = 0; k < 4; ++k)
        m.base_color[k] = 1.0f;
    m.metallic = 0.0f;
    m.roughness = 1.0f;
    m.normal_scale = 1.0f;
    return m;
}

static float clamp01(double x) { return x < 0 ? 0.0f : x > 1 ? 1.0f : (float)x; }

/* One "Kd", "d", "Tr", "Pm" or "Pr" statement (values at p, before stop) applied to m.
 * Statements whose first value is an option or a name ("Kd spectral f.rfl", "d -halo 0.5") are
 * legal MTL this reader does not interpret: they leave m as it is. */
static mb_result mtl_statement(const char *key, size_t klen, const char *p, const char *stop, locale_t loc,
                               mb_material *m, const char *mtl_path, uint64_t line, mb_error *err)
{
    double x[3];
    int n = 0;
    while (n < 3) {
        p = skip_blank(p, stop);
        if (p == stop)
            break;
        const char *q = mb_parse_double(p, stop, loc, &x[n]);
        if (!q || (q < stop && !mb_is_blank(*q)) || !isfinite(x[n])) {
            int option = (*p >= 'a' && *p <= 'z') || (*p == '-' && p + 1 < stop && p[1] >= 'a' && p[1] <= 'z');
            if (n == 0 && option)
                return MB_OK;
            return mb_read_error_at(err, mtl_path, line, "'%.*s' value is not a number", (int)klen, key);
        }
        ++n;
        p = q;
    }
    if (n == 0 || (key[0] != 'K' && n != 1) || (key[0] == 'K' && n == 2))
        return mb_read_error_at(err, mtl_path, line, "'%.*s' needs %s", (int)klen, key,
                                key[0] == 'K' ? "1 or 3 values" : "one value");
    if (key[0] == 'K')
        for (int k = 0; k < 3; ++k)
            m->base_color[k] = clamp01(x[n == 1 ? 0 : k]);
    else if (key[0] == 'd')
        m->base_color[3] = clamp01(x[0]);
    else if (key[0] == 'T')
        m->base_color[3] = clamp01(1.0 - x[0]);
    else if (key[1] == 'm')
        m->metallic = clamp01(x[0]);
    else
        m->roughness = clamp01(x[0]);
    return MB_OK;
}

static int mtl_key_is(const char *key, size_t klen, const char *word)
{
    return klen == strlen(word) && !memcmp(key, word, klen);
}

/* Reads one MTL file into entries (appended). A missing or empty file adds nothing. */
static mb_result read_mtl(const char *mtl_path, locale_t loc, mb_grow *entries, int *opened,
                          const mb_load_options *opts, mb_error *err)
{
    int bump_warned = 0;
    mb_mapped_file f;
    mb_error ignored;
    *opened = mb_map_file(mtl_path, &f, &ignored) == MB_OK;
    if (!*opened)
        return MB_OK;
    mb_result r = MB_OK;
    mtl_entry *cur = NULL;
    uint64_t line = 0;
    const char *p = f.data, *end = f.data + f.size;
    while (p < end && r == MB_OK) {
        ++line;
        const char *eol = memchr(p, '\n', (size_t)(end - p));
        if (!eol)
            eol = end;
        const char *hash = memchr(p, '#', (size_t)(eol - p));
        const char *stop = hash ? hash : eol;
        p = skip_blank(p, stop);
        const char *key = p;
        while (p < stop && !mb_is_blank(*p))
            ++p;
        size_t klen = (size_t)(p - key);
        p = skip_blank(p, stop);
        if (mtl_key_is(key, klen, "newmtl")) {
            const char *e = stop;
            while (e > p && mb_is_blank(e[-1]))
                --e;
            char *name = malloc((size_t)(e - p) + 1);
            cur = name ? mb_grow_push(entries, sizeof(mtl_entry), 1) : NULL;
            if (!cur) {
                free(name);
                r = mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory", mtl_path);
                break;
            }
            memcpy(name, p, (size_t)(e - p));
            name[e - p] = '\0';
            cur->name = name;
            cur->material = obj_default_material(name);
            memset(cur->maps, 0, sizeof cur->maps);
            cur->pm_given = 0;
        } else if (cur && (mtl_key_is(key, klen, "Kd") || mtl_key_is(key, klen, "d") || mtl_key_is(key, klen, "Tr") ||
                           mtl_key_is(key, klen, "Pm") || mtl_key_is(key, klen, "Pr"))) {
            r = mtl_statement(key, klen, p, stop, loc, &cur->material, mtl_path, line, err);
            cur->pm_given |= mtl_key_is(key, klen, "Pm");
        } else if (cur && ((klen > 4 && !memcmp(key, "map_", 4)) || mtl_key_is(key, klen, "norm"))) {
            r = mtl_map_statement(key, stop, mtl_path, cur, err);
        }
        /* Blender writes a normal map as map_Bump (and reads it back so); by the MTL format it is
         * a height map, which no pass reads: a bake that reads the high poly's textures says so
         * once rather than bake without the user's normal map. */
        if (cur && !bump_warned && opts && opts->texture_uvs && p < stop &&
            (mtl_key_is(key, klen, "map_Bump") || mtl_key_is(key, klen, "bump"))) {
            bump_warned = 1;
            mb_load_warn(opts, "%s: line %llu: %.*s is a height map by the MTL format and is not read: a normal map "
                         "written there (as Blender exports one) is read when the statement is 'norm'", mtl_path,
                         (unsigned long long)line, (int)klen, key);
        }
        p = eol + 1;
    }
    mb_unmap_file(&f);
    return r;
}

/* The OBJ's folder joined with an mtllib name (absolute names as they are). */
static int mtl_path_for(const char *obj_path, const char *lib, char *buf, size_t cap)
{
    const char *slash = strrchr(obj_path, '/');
    int n = lib[0] == '/' || !slash ? snprintf(buf, cap, "%s", lib)
                                    : snprintf(buf, cap, "%.*s/%s", (int)(slash - obj_path), obj_path, lib);
    return n >= 0 && (size_t)n < cap;
}

/* The 1-based index of path in m's texture files, added when new; 0 when out of memory. */
static int add_texture_file(mb_mesh *m, const char *path)
{
    for (size_t i = 0; i < m->texture_file_count; ++i)
        if (!strcmp(m->texture_files[i], path))
            return (int)i + 1;
    char **grown = realloc(m->texture_files, (m->texture_file_count + 1) * sizeof *grown);
    if (!grown)
        return 0;
    m->texture_files = grown;
    if (!(grown[m->texture_file_count] = strdup(path)))
        return 0;
    return (int)++m->texture_file_count;
}

/* Walks one kind of naming statement (the obj_use list at uses_offset of each chunk: usemtl, or
 * o/g) in file order: tm[t] gets triangle t's name's index in *used (the names, as char *, in
 * order of first use; first names the triangles before the first statement). The walk that
 * materials and parts share. */
static mb_result name_triangles(const mb_mesh *m, obj_chunk *chunks, size_t nchunks, size_t uses_offset,
                                const uint64_t *tri_base, const char *first, uint32_t *tm, mb_grow *used,
                                const char *path, mb_error *err)
{
    const char *current = first;
    uint32_t current_id = UINT32_MAX;
    uint64_t t = 0;
    for (size_t k = 0; k <= nchunks; ++k) {
        const mb_grow *uses = k < nchunks ? (const mb_grow *)((const char *)&chunks[k] + uses_offset) : NULL;
        size_t nu = uses ? uses->size : 1;
        for (size_t u = 0; u < nu; ++u) {
            uint64_t until = uses ? tri_base[k] + ((const obj_use *)uses->data)[u].triangle : m->triangle_count;
            if (until > t && current_id == UINT32_MAX) { /* first triangle of this name: find or add it */
                const char *const *names = used->data;
                for (size_t i = 0; i < used->size && current_id == UINT32_MAX; ++i)
                    if (!strcmp(names[i], current))
                        current_id = (uint32_t)i;
                if (current_id == UINT32_MAX) {
                    const char **slot = mb_grow_push(used, sizeof(char *), 1);
                    if (!slot)
                        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for names", path);
                    *slot = current;
                    current_id = (uint32_t)(used->size - 1);
                }
            }
            for (; t < until; ++t)
                tm[t] = current_id;
            if (uses) {
                const char *next = (const char *)chunks[k].names.data + ((const obj_use *)uses->data)[u].name;
                if (strcmp(next, current))
                    current_id = UINT32_MAX;
                current = next;
            }
        }
    }
    return MB_OK;
}

/* The parts (o and g) in order of first use and the triangle -> part map; none without o or g. */
static mb_result build_parts(mb_mesh *m, obj_chunk *chunks, size_t nchunks, const uint64_t *tri_base,
                             const char *path, mb_error *err)
{
    size_t uses = 0;
    for (size_t k = 0; k < nchunks; ++k)
        uses += chunks[k].part_uses.size;
    if (!uses)
        return MB_OK;
    mb_grow used = {0};
    uint32_t *tp = malloc((m->triangle_count ? m->triangle_count : 1) * sizeof *tp);
    mb_result r = tp ? name_triangles(m, chunks, nchunks, offsetof(obj_chunk, part_uses), tri_base, "", tp, &used,
                                      path, err)
                     : mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for parts", path);
    mb_part *parts = r == MB_OK ? calloc(used.size ? used.size : 1, sizeof *parts) : NULL;
    if (r == MB_OK && !parts)
        r = mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for parts", path);
    if (r == MB_OK) {
        const char *const *names = used.data;
        for (size_t i = 0; i < used.size; ++i)
            snprintf(parts[i].name, sizeof parts[i].name, "%s", names[i]);
        m->parts = parts;
        m->part_count = used.size;
        m->triangle_parts = tp;
        tp = NULL;
    }
    free(tp);
    mb_grow_free(&used);
    return r;
}

/* Materials in order of first use and the triangle -> material map. */
/* Warns of the first usemtl (in file order) whose name no entry defines: it reads as the default
 * material. chunks' lines count from line_base[k]. */
static void warn_undefined_material(const obj_chunk *chunks, size_t nchunks, const uint64_t *line_base,
                                    const mb_grow *entries, const char *path, const mb_load_options *opts)
{
    const mtl_entry *e = entries->data;
    for (size_t k = 0; k < nchunks; ++k)
        for (size_t u = 0; u < chunks[k].uses.size; ++u) {
            const obj_use *use = (const obj_use *)chunks[k].uses.data + u;
            const char *name = (const char *)chunks[k].names.data + use->name;
            size_t j = 0;
            while (j < entries->size && strcmp(e[j].name, name))
                ++j;
            if (j == entries->size) {
                mb_load_warn(opts, "%s: line %llu: usemtl '%s' names a material no mtllib defines: it reads as "
                             "the default material (white, dielectric, roughness 1)", path,
                             (unsigned long long)(line_base[k] + use->line), name);
                return;
            }
        }
}

static mb_result build_materials(mb_mesh *m, obj_chunk *chunks, size_t nchunks, const uint64_t *tri_base,
                                 const uint64_t *line_base, const char *path, locale_t loc,
                                 const mb_load_options *opts, mb_error *err)
{
    size_t uses = 0;
    for (size_t k = 0; k < nchunks; ++k)
        uses += chunks[k].uses.size;
    if (!uses)
        return MB_OK;
    mb_grow entries = {0}, used = {0}; /* mtl_entry from the files; char * names in use order */
    mb_result r = MB_OK;
    int all_read = 1, any_read = 0; /* every mtllib named was read; one was */
    for (size_t k = 0; k < nchunks && r == MB_OK; ++k)
        for (const char *lib = chunks[k].libs.data; lib && lib < (const char *)chunks[k].libs.data + chunks[k].libs.size;
             lib += strlen(lib) + 1) {
            char mtl[4096];
            int opened = 0;
            if (*lib && mtl_path_for(path, lib, mtl, sizeof mtl))
                r = read_mtl(mtl, loc, &entries, &opened, opts, err);
            if (r != MB_OK)
                break;
            if (!opened && all_read)
                mb_load_warn(opts, "%s: mtllib '%s' cannot be read: its materials (usemtl) read as the default "
                             "material (white, dielectric, roughness 1)", path, lib);
            all_read &= opened;
            any_read |= opened;
        }
    if (r == MB_OK && all_read && any_read) /* without a library, usemtl names only group triangles */
        warn_undefined_material(chunks, nchunks, line_base, &entries, path, opts);
    uint32_t *tm = r == MB_OK ? malloc((m->triangle_count ? m->triangle_count : 1) * sizeof *tm) : NULL;
    if (r == MB_OK && !tm)
        r = mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for materials", path);
    /* The material before the first use is "default". */
    if (r == MB_OK)
        r = name_triangles(m, chunks, nchunks, offsetof(obj_chunk, uses), tri_base, "default", tm, &used, path, err);
    mb_material *mats = r == MB_OK ? calloc(used.size ? used.size : 1, sizeof *mats) : NULL;
    if (r == MB_OK && !mats)
        r = mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for materials", path);
    if (r == MB_OK) {
        const char *const *names = used.data;
        const mtl_entry *e = entries.data;
        for (size_t i = 0; i < used.size && r == MB_OK; ++i) {
            mats[i] = obj_default_material(names[i]);
            for (size_t j = entries.size; j-- > 0;) /* a later definition of a name wins */
                if (!strcmp(e[j].name, names[i])) {
                    mats[i] = e[j].material;
                    if (e[j].maps[MTL_MAP_PM] && !e[j].pm_given)
                        mats[i].metallic = 1.0f; /* the map alone says how metallic */
                    for (int k = 0; k < MTL_MAPS && r == MB_OK; ++k)
                        if (e[j].maps[k] && !(mtl_map_ref(&mats[i], k)->file = add_texture_file(m, e[j].maps[k])))
                            r = mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for materials", path);
                    break;
                }
        }
        m->materials = mats;
        m->material_count = used.size;
        m->triangle_materials = tm;
        tm = NULL;
    }
    free(tm);
    for (size_t j = 0; j < entries.size; ++j) {
        free(((mtl_entry *)entries.data)[j].name);
        for (int k = 0; k < MTL_MAPS; ++k)
            free(((mtl_entry *)entries.data)[j].maps[k]);
    }
    mb_grow_free(&entries);
    mb_grow_free(&used);
    return r;
}

/* ------------------------------------------------------------------ the loader */

typedef struct corner_fault {
    uint64_t corner; /* UINT64_MAX: none */
    int kind;        /* 0 v, 1 vt, 2 vn */
    long long index; /* 0-based as resolved */
} corner_fault;

/* Resolves chunk k's corners into the mesh: indices, UVs (flipped), and absolute vn indices
 * left in the chunk's cn array for assign_normals. Records the chunk's first bad corner. */
static void resolve_chunk(obj_chunk *c, const size_t base[3], size_t tri_base, const size_t total[3], mb_mesh *m,
                          const float *vt, corner_fault *fault)
{
    const uint32_t *cv = c->cv.data, *ct = c->ct.data;
    uint32_t *cn = c->cn.data;
    size_t corners = c->cv.size;
    fault->corner = UINT64_MAX;
    for (size_t i = 0; i < corners; ++i) {
        long long v = obj_decode(cv[i], base[0]);
        if (v < 0 || (uint64_t)v >= total[0]) {
            *fault = (corner_fault){i, 0, v};
            return;
        }
        m->indices[3 * tri_base + i] = (uint32_t)v;
        if (m->uvs) {
            float *uv = m->uvs + 2 * (3 * tri_base + i);
            if (ct[i] == OBJ_ABSENT) {
                uv[0] = 0.0f;
                uv[1] = mb_flip_v(0.0f);
            } else {
                long long t = obj_decode(ct[i], base[1]);
                if (t < 0 || (uint64_t)t >= total[1]) {
                    *fault = (corner_fault){i, 1, t};
                    return;
                }
                uv[0] = vt[2 * t];
                uv[1] = mb_flip_v(vt[2 * t + 1]);
            }
        }
        if (cn[i] != OBJ_ABSENT) {
            long long n = obj_decode(cn[i], base[2]);
            if (n < 0 || (uint64_t)n >= total[2]) {
                *fault = (corner_fault){i, 2, n};
                return;
            }
            cn[i] = (uint32_t)n;
        }
    }
}

mb_result mb_obj_load(const char *path, const mb_load_options *opts, int threads, int flat_shading, int skip_uvs,
                      mb_mesh *out, mb_error *err)
{
    mb_mapped_file file;
    mb_result r = mb_reader_open(path, out, &file, err);
    if (r != MB_OK)
        return r;
    const int bom = mb_text_encoding_check(path, &file, err);
    if (bom < 0) {
        mb_unmap_file(&file);
        return MB_ERR_INPUT;
    }
    locale_t loc = mb_c_locale_new();
    int nthreads = threads > 0 ? threads : omp_get_max_threads();
    nthreads = nthreads < 1 ? 1 : nthreads > 64 ? 64 : nthreads;
    size_t nchunks = (size_t)nthreads;
    if (nchunks < file.size / OBJ_PART)
        nchunks = file.size / OBJ_PART < 1024 ? file.size / OBJ_PART : 1024;
    if (nchunks > file.size / OBJ_MIN_CHUNK)
        nchunks = file.size / OBJ_MIN_CHUNK ? file.size / OBJ_MIN_CHUNK : 1;
    obj_chunk *chunks = calloc(nchunks, sizeof *chunks);
    if (!chunks) {
        mb_unmap_file(&file);
        mb_c_locale_free(loc);
        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory", path);
    }
    const char *end = file.data + file.size;
    for (size_t k = 0; k < nchunks; ++k) {
        const char *b = k ? chunks[k - 1].end : file.data + bom;
        const char *e = k + 1 == nchunks ? end : file.data + file.size / nchunks * (k + 1);
        if (e < b)
            e = b;
        if (e < end) { /* up to and including the next newline */
            const char *nl = memchr(e, '\n', (size_t)(end - e));
            e = nl ? nl + 1 : end;
        }
        chunks[k].begin = b;
        chunks[k].end = e;
        chunks[k].skip_uvs = skip_uvs;
    }
#pragma omp parallel for num_threads(nthreads) schedule(dynamic, 1)
    for (long k = 0; k < (long)nchunks; ++k)
        parse_chunk(&chunks[k], &file, loc);

    /* each chunk's first line number less one, for what is said of a chunk's lines */
    uint64_t *line_bases = calloc(nchunks, sizeof *line_bases);
    if (!line_bases)
        r = mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory", path);
    for (size_t k = 1; line_bases && k < nchunks; ++k)
        line_bases[k] = line_bases[k - 1] + chunks[k - 1].lines;
    /* the first error in file order */
    for (size_t k = 0; k < nchunks && r == MB_OK; ++k) {
        if (chunks[k].error != MB_OK) {
            if (chunks[k].error == MB_ERR_NOMEM)
                r = mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory reading line %llu", path,
                                 (unsigned long long)(line_bases[k] + chunks[k].error_line));
            else
                r = mb_read_error_at(err, path, line_bases[k] + chunks[k].error_line, "%s", chunks[k].message);
        }
    }

    size_t total[3] = {0, 0, 0}, tris = 0, split = 0;
    int has_colors = 0, any_t = 0, any_n = 0;
    size_t *bases = calloc(4 * nchunks, sizeof *bases); /* per chunk: v, vt, vn, triangle */
    uint64_t *tri_base = calloc(nchunks, sizeof *tri_base);
    if (r == MB_OK && (!bases || !tri_base))
        r = mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory", path);
    for (size_t k = 0; k < nchunks && r == MB_OK; ++k) {
        bases[4 * k + 0] = total[0];
        bases[4 * k + 1] = total[1];
        bases[4 * k + 2] = total[2];
        bases[4 * k + 3] = tris;
        tri_base[k] = tris;
        total[0] += chunks[k].v.size;
        total[1] += chunks[k].vt.size;
        total[2] += chunks[k].vn.size;
        tris += chunks[k].cv.size / 3;
        split += chunks[k].polygons_split;
        has_colors |= chunks[k].has_colors;
        any_t |= chunks[k].any_t;
        any_n |= chunks[k].any_n;
    }
    if (r == MB_OK && total[0] >= UINT32_MAX)
        r = mb_error_set(err, MB_ERR_INPUT, "%s: %zu vertices exceed the 32-bit index limit", path, total[0]);
    if (r == MB_OK && tris == 0)
        r = mb_error_set(err, MB_ERR_INPUT, "%s: no triangles", path);

    mb_mesh m;
    memset(&m, 0, sizeof m);
    float *vt = NULL, *vn = NULL;
    if (r == MB_OK) {
        m.vertex_count = total[0];
        m.triangle_count = tris;
        m.polygons_split = split;
        size_t *vertices = malloc(nchunks * sizeof *vertices);
        for (size_t k = 0; vertices && k < nchunks; ++k)
            vertices[k] = chunks[k].v.size;
        m.positions = join(chunks, nchunks, offsetof(obj_chunk, v), 3 * sizeof(double), total[0], NULL, NULL, NULL);
        float *rgb = has_colors && vertices ? join(chunks, nchunks, offsetof(obj_chunk, colors), 3 * sizeof(float),
                                                   total[0], chunk_has_colors, fill_white, vertices)
                                            : NULL;
        free(vertices);
        if (rgb) { /* RGB -> RGBA in place, from the back */
            float *rgba = realloc(rgb, (total[0] ? total[0] : 1) * 4 * sizeof(float));
            if (rgba) {
                for (size_t i = total[0]; i-- > 0;) {
                    float c[3] = {rgba[3 * i], rgba[3 * i + 1], rgba[3 * i + 2]};
                    for (int k = 0; k < 3; ++k)
                        rgba[4 * i + k] = clamp01(c[k]);
                    rgba[4 * i + 3] = 1.0f;
                }
                m.colors = rgba;
            } else {
                free(rgb);
            }
        }
        if (r == MB_OK && m.positions)
            r = apply_polypaint(&m, chunks, nchunks, path, err);
        vt = any_t ? join(chunks, nchunks, offsetof(obj_chunk, vt), 2 * sizeof(float), total[1], NULL, NULL, NULL) : NULL;
        vn = any_n ? join(chunks, nchunks, offsetof(obj_chunk, vn), 3 * sizeof(float), total[2], NULL, NULL, NULL) : NULL;
        m.indices = malloc(3 * tris * sizeof(uint32_t));
        m.uvs = any_t ? malloc(6 * tris * sizeof(float)) : NULL;
        if (!m.positions || (has_colors && !m.colors) || (any_t && (!vt || !m.uvs)) || (any_n && !vn) || !m.indices)
            r = mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for %zu triangles", path, tris);
    }
    corner_fault *faults = r == MB_OK ? calloc(nchunks, sizeof *faults) : NULL;
    if (r == MB_OK && !faults)
        r = mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory", path);
    if (r == MB_OK) {
#pragma omp parallel for num_threads(nthreads) schedule(dynamic, 1)
        for (long k = 0; k < (long)nchunks; ++k) {
            resolve_chunk(&chunks[k], bases + 4 * k, bases[4 * k + 3], total, &m, vt, &faults[k]);
            mb_grow_free(&chunks[k].cv);
            mb_grow_free(&chunks[k].ct);
        }
        for (size_t k = 0; k < nchunks && r == MB_OK; ++k) {
            if (faults[k].corner != UINT64_MAX) {
                static const char *const what[3] = {"vertex", "texture coordinate (vt)", "normal (vn)"};
                uint64_t line = line_of_triangle(chunks[k].begin, chunks[k].end, faults[k].corner / 3);
                int kind = faults[k].kind;
                r = mb_read_error_at(err, path, line_bases[k] + line,
                                     "face uses %s %lld, out of range (the file has %zu)", what[kind],
                                     faults[k].index + 1, total[kind]);
            }
        }
    }
    free(faults);
    if (r == MB_OK && any_n)
        r = flat_shading && faces_are_flat(chunks, nchunks, vn) ? assign_face_normals(&m, chunks, nchunks, vn, path, err)
                                                                : assign_normals(&m, chunks, nchunks, vn, path, err);
    free(vt);
    free(vn);
    if (r == MB_OK)
        r = build_materials(&m, chunks, nchunks, tri_base, line_bases, path, loc, opts, err);
    if (r == MB_OK)
        r = build_parts(&m, chunks, nchunks, tri_base, path, err);
    size_t freeform = 0, first = nchunks; /* free-form statements, the chunk of the first */
    for (size_t k = 0; r == MB_OK && k < nchunks; ++k) {
        if (chunks[k].freeform && first == nchunks)
            first = k;
        freeform += chunks[k].freeform;
    }
    if (r == MB_OK && freeform)
        mb_load_warn(opts, "%s: line %llu: free-form geometry (curv, curv2, surf: %zu statements) is not read: only "
                     "polygon faces (f) become triangles", path,
                     (unsigned long long)(line_bases[first] + chunks[first].freeform_line), freeform);
    for (size_t k = 0; k < nchunks; ++k)
        chunk_free(&chunks[k]);
    free(chunks);
    free(bases);
    free(tri_base);
    free(line_bases);
    mb_unmap_file(&file);
    mb_c_locale_free(loc);
    return mb_reader_hand_over(r, &m, out);
}
