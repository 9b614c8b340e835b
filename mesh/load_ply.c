/* load_ply.c - PLY (ascii, binary_little_endian, binary_big_endian) straight into mb_mesh.
 *
 * Header: "ply", "format <kind> <version>", comment and obj_info lines, then elements with
 * their properties in any order and of any type (char..double, with the int8..float64 aliases),
 * lists with any integer count type, up to "end_header". Elements may come in any order.
 * Read from them:
 * - vertex: x y z (required), nx ny nz, UVs as u/v, s/t, texture_u/texture_v or
 *   texture_s/texture_t, colours red green blue [alpha] (also diffuse_*): integer types are
 *   scaled by the type's maximum (uchar / 255), float types taken as they are, clamped to [0, 1];
 * - face: vertex_indices (or vertex_index) polygons, fan-triangulated, and MeshLab's per-corner
 *   "texcoord" list (u v per corner), which wins over vertex UVs;
 * - tristrips: vertex_indices strips as Stanford's scans store them, -1 restarting a strip;
 *   triangles of a strip with a repeated vertex are stitching, not surface, and are dropped.
 * Every other element and property is skipped by its declared size; per-face colours (red, green,
 * blue on element face), which some exporters write instead of vertex colours, are named in a
 * warning, since the bake's vertex-color reads only the vertices'. Counts are checked against
 * the bytes that follow before anything is allocated, so a header announcing billions of
 * elements in a small file is "truncated", never a huge allocation. */
#define _POSIX_C_SOURCE 200809L
#include "mesh/mesh_format.h"
#include "mesh/reader.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>

typedef enum ply_type { PT_NONE = 0, PT_I8, PT_U8, PT_I16, PT_U16, PT_I32, PT_U32, PT_F32, PT_F64 } ply_type;

typedef enum ply_role {
    R_NONE = 0, R_X, R_Y, R_Z, R_NX, R_NY, R_NZ, R_U, R_V, R_RED, R_GREEN, R_BLUE, R_ALPHA, R_INDICES, R_TEXCOORD,
    R_COUNT
} ply_role;

typedef enum ply_kind { E_OTHER = 0, E_VERTEX, E_FACE, E_STRIPS } ply_kind;

#define PLY_MAX_ELEMENTS 32
#define PLY_MAX_PROPS 64
#define PLY_MAX_HEADER ((size_t)1 << 20)

typedef struct ply_prop {
    ply_type type, count_type; /* count_type: PT_NONE for scalars */
    ply_role role;
} ply_prop;

typedef struct ply_element {
    char name[64];
    uint64_t count;
    ply_kind kind;
    int prop_count;
    ply_prop props[PLY_MAX_PROPS];
} ply_element;

typedef struct ply_header {
    int binary, big_endian;
    int element_count;
    ply_element elements[PLY_MAX_ELEMENTS];
    size_t body;        /* offset of the first body byte */
    uint64_t body_line; /* line number of the body's first line (ascii) */
    uint64_t face_color_line; /* header line of the first face colour property, 0 for none */
} ply_header;

static const struct {
    const char *name;
    ply_type type;
} ply_type_names[] = {
    {"char", PT_I8},     {"int8", PT_I8},       {"uchar", PT_U8},     {"uint8", PT_U8},     {"short", PT_I16},
    {"int16", PT_I16},   {"ushort", PT_U16},    {"uint16", PT_U16},   {"int", PT_I32},      {"int32", PT_I32},
    {"uint", PT_U32},    {"uint32", PT_U32},    {"float", PT_F32},    {"float32", PT_F32},  {"double", PT_F64},
    {"float64", PT_F64},
};

static ply_type type_of(const char *t)
{
    for (size_t i = 0; i < sizeof ply_type_names / sizeof ply_type_names[0]; ++i)
        if (!strcmp(t, ply_type_names[i].name))
            return ply_type_names[i].type;
    return PT_NONE;
}

static size_t type_size(ply_type t)
{
    static const size_t sizes[] = {0, 1, 1, 2, 2, 4, 4, 4, 8};
    return sizes[t];
}

static int type_is_float(ply_type t) { return t == PT_F32 || t == PT_F64; }

/* The largest value of an integer type: what a full-intensity colour component holds. */
static double type_max(ply_type t)
{
    static const double maxima[] = {1, 127, 255, 32767, 65535, 2147483647.0, 4294967295.0, 1, 1};
    return maxima[t];
}

static ply_role role_of(ply_kind kind, const char *name, int is_list)
{
    static const struct {
        const char *name;
        ply_role role;
    } vertex[] = {
        {"x", R_X},           {"y", R_Y},           {"z", R_Z},
        {"nx", R_NX},         {"ny", R_NY},         {"nz", R_NZ},
        {"u", R_U},           {"s", R_U},           {"texture_u", R_U},
        {"texture_s", R_U},   {"v", R_V},           {"t", R_V},
        {"texture_v", R_V},   {"texture_t", R_V},   {"red", R_RED},
        {"diffuse_red", R_RED}, {"green", R_GREEN}, {"diffuse_green", R_GREEN},
        {"blue", R_BLUE},     {"diffuse_blue", R_BLUE}, {"alpha", R_ALPHA},
        {"diffuse_alpha", R_ALPHA},
    };
    if (kind == E_VERTEX && !is_list)
        for (size_t i = 0; i < sizeof vertex / sizeof vertex[0]; ++i)
            if (!strcmp(name, vertex[i].name))
                return vertex[i].role;
    if ((kind == E_FACE || kind == E_STRIPS) && is_list &&
        (!strcmp(name, "vertex_indices") || !strcmp(name, "vertex_index")))
        return R_INDICES;
    if (kind == E_FACE && is_list && !strcmp(name, "texcoord"))
        return R_TEXCOORD;
    return R_NONE;
}

/* ------------------------------------------------------------------ header */

static mb_result header_error(mb_error *err, const char *path, uint64_t line, const char *what)
{
    return mb_read_error_at(err, path, line, "malformed PLY header: %s", what);
}

static int split_words(char *s, char **w, int max)
{
    int n = 0;
    while (*s) {
        while (*s && mb_is_blank(*s))
            *s++ = '\0';
        if (!*s)
            break;
        if (n == max)
            return max + 1;
        w[n++] = s;
        while (*s && !mb_is_blank(*s))
            ++s;
    }
    return n;
}

static mb_result parse_header(const mb_mapped_file *f, const char *path, ply_header *h, mb_error *err)
{
    memset(h, 0, sizeof *h);
    const char *p = f->data, *end = f->data + f->size;
    uint64_t line = 0;
    int have_format = 0;
    char buf[1024], *w[8];
    for (;;) {
        ++line;
        if ((size_t)(p - f->data) > PLY_MAX_HEADER)
            return mb_error_set(err, MB_ERR_INPUT, "%s: malformed PLY header (no end_header in the first MiB)", path);
        const char *eol = memchr(p, '\n', (size_t)(end - p));
        if (!eol)
            return line == 1 ? mb_error_set(err, MB_ERR_INPUT, "%s: not a PLY file (no 'ply' line)", path)
                             : mb_error_set(err, MB_ERR_INPUT, "%s: malformed PLY header (no end_header)", path);
        size_t len = (size_t)(eol - p);
        if (len >= sizeof buf)
            return header_error(err, path, line, "line longer than 1 KiB");
        memcpy(buf, p, len);
        buf[len] = '\0';
        p = eol + 1;
        int n = split_words(buf, w, 6);
        if (line == 1) {
            if (n != 1 || (strcmp(w[0], "ply") && strcmp(w[0], "PLY")))
                return mb_error_set(err, MB_ERR_INPUT, "%s: not a PLY file (no 'ply' line)", path);
            continue;
        }
        if (n == 0)
            return header_error(err, path, line, "empty line");
        if (!strcmp(w[0], "comment") || !strcmp(w[0], "obj_info"))
            continue;
        if (!have_format) {
            double version;
            if (n != 3 || strcmp(w[0], "format") || !mb_parse_double(w[2], w[2] + strlen(w[2]), (locale_t)0, &version))
                return header_error(err, path, line, "expected 'format <ascii|binary_little_endian|binary_big_endian> 1.0'");
            if (!strcmp(w[1], "ascii"))
                h->binary = 0;
            else if (!strcmp(w[1], "binary_little_endian"))
                h->binary = 1;
            else if (!strcmp(w[1], "binary_big_endian"))
                h->binary = h->big_endian = 1;
            else
                return header_error(err, path, line, "unknown format");
            have_format = 1;
        } else if (!strcmp(w[0], "element")) {
            long long count;
            const char *e = n == 3 ? mb_parse_int(w[2], w[2] + strlen(w[2]), &count) : NULL;
            if (!e || *e || count < 0)
                return header_error(err, path, line, "expected 'element <name> <count>'");
            if (h->element_count == PLY_MAX_ELEMENTS)
                return header_error(err, path, line, "more than 32 elements");
            for (int i = 0; i < h->element_count; ++i)
                if (!strcmp(h->elements[i].name, w[1]))
                    return header_error(err, path, line, "an element is declared twice");
            ply_element *el = &h->elements[h->element_count++];
            snprintf(el->name, sizeof el->name, "%s", w[1]);
            el->count = (uint64_t)count;
            el->kind = !strcmp(w[1], "vertex") ? E_VERTEX : !strcmp(w[1], "face") ? E_FACE
                                                      : !strcmp(w[1], "tristrips") ? E_STRIPS : E_OTHER;
        } else if (!strcmp(w[0], "property")) {
            if (h->element_count == 0)
                return header_error(err, path, line, "property before any element");
            ply_element *el = &h->elements[h->element_count - 1];
            if (el->prop_count == PLY_MAX_PROPS)
                return header_error(err, path, line, "more than 64 properties in one element");
            ply_prop *pr = &el->props[el->prop_count];
            const char *name;
            if (n == 5 && !strcmp(w[1], "list")) {
                pr->count_type = type_of(w[2]);
                pr->type = type_of(w[3]);
                name = w[4];
                if (pr->count_type == PT_NONE || type_is_float(pr->count_type))
                    return header_error(err, path, line, "a list's count type must be an integer type");
            } else if (n == 3) {
                pr->count_type = PT_NONE;
                pr->type = type_of(w[1]);
                name = w[2];
            } else {
                return header_error(err, path, line, "expected 'property <type> <name>' or 'property list <type> <type> <name>'");
            }
            if (pr->type == PT_NONE)
                return header_error(err, path, line, "unknown property type");
            pr->role = role_of(el->kind, name, pr->count_type != PT_NONE);
            if (el->kind == E_FACE && pr->count_type == PT_NONE && !h->face_color_line &&
                role_of(E_VERTEX, name, 0) >= R_RED && role_of(E_VERTEX, name, 0) <= R_BLUE)
                h->face_color_line = line;
            if (pr->role == R_INDICES && type_is_float(pr->type))
                return header_error(err, path, line, "vertex indices must be integers");
            for (int i = 0; i < el->prop_count; ++i)
                if (pr->role != R_NONE && el->props[i].role == pr->role)
                    return header_error(err, path, line, "a vertex or face property is declared twice");
            ++el->prop_count;
        } else if (!strcmp(w[0], "end_header")) {
            if (n != 1)
                return header_error(err, path, line, "text after end_header");
            h->body = (size_t)(p - f->data);
            h->body_line = line + 1;
            return MB_OK;
        } else {
            return header_error(err, path, line, "unknown keyword");
        }
    }
}

/* ------------------------------------------------------------------ body values */

typedef struct ply_body {
    const char *p, *end;
    int binary, big_endian;
    uint64_t line; /* ascii: line of the next token */
    locale_t loc;
} ply_body;

/* Next value of type t as a double. 0 at the end of the data or (ascii) on a token that is not
 * a number (*bad set then). */
static int read_value(ply_body *b, ply_type t, double *out, int *bad)
{
    *bad = 0;
    if (b->binary) {
        size_t n = type_size(t);
        if ((size_t)(b->end - b->p) < n)
            return 0;
        unsigned char v[8];
        if (b->big_endian)
            for (size_t i = 0; i < n; ++i)
                v[i] = (unsigned char)b->p[n - 1 - i];
        else
            memcpy(v, b->p, n);
        b->p += n;
        switch (t) {
        case PT_I8: *out = (int8_t)v[0]; break;
        case PT_U8: *out = v[0]; break;
        case PT_I16: { int16_t x; memcpy(&x, v, 2); *out = x; break; }
        case PT_U16: { uint16_t x; memcpy(&x, v, 2); *out = x; break; }
        case PT_I32: { int32_t x; memcpy(&x, v, 4); *out = x; break; }
        case PT_U32: { uint32_t x; memcpy(&x, v, 4); *out = x; break; }
        case PT_F32: { float x; memcpy(&x, v, 4); *out = x; break; }
        default: { double x; memcpy(&x, v, 8); *out = x; break; }
        }
        return 1;
    }
    const char *p = b->p;
    while (p < b->end && mb_is_space(*p))
        b->line += *p++ == '\n';
    if (p == b->end) {
        b->p = p;
        return 0;
    }
    const char *q = mb_parse_double(p, b->end, b->loc, out);
    if (!q || (q < b->end && !mb_is_space(*q))) {
        *bad = 1;
        b->p = p;
        return 0;
    }
    b->p = q;
    return 1;
}

/* The least number of body bytes one record of el can take (ascii: a character and a
 * separator per value; lists: their count). */
static uint64_t min_record_bytes(const ply_body *b, const ply_element *el)
{
    uint64_t n = 0;
    for (int i = 0; i < el->prop_count; ++i)
        n += b->binary ? type_size(el->props[i].count_type ? el->props[i].count_type : el->props[i].type) : 2;
    return n;
}

/* ------------------------------------------------------------------ the loader */

typedef struct ply_state {
    const char *path;
    mb_error *err;
    const ply_header *h;
    ply_body body;
    uint64_t nv;
    mb_mesh *m;
    float *vertex_uv;   /* 2 per vertex when the vertices have UVs */
    mb_grow tris;       /* uint32 x 3 */
    mb_grow corner_uv;  /* float x 6 per triangle once a face brought texcoords (NaN: none) */
    mb_grow polygon;    /* uint32 corners of the face being read */
    mb_grow polygon_uv; /* float x 2 per corner of that face */
} ply_state;

/* "path:line: message" for ascii bodies, "path: message" for binary ones. */
static mb_result body_error(ply_state *s, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

static mb_result body_error(ply_state *s, const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (s->body.binary)
        return mb_error_set(s->err, MB_ERR_INPUT, "%s: %s", s->path, msg);
    return mb_read_error_at(s->err, s->path, s->body.line, "%s", msg);
}

static mb_result value_error(ply_state *s, const ply_element *el, uint64_t r, int bad)
{
    if (bad)
        return body_error(s, "malformed PLY: %s %llu has a value that is not a number", el->name, (unsigned long long)r);
    return body_error(s, "truncated PLY: %s %llu of %llu is incomplete", el->name, (unsigned long long)r,
                      (unsigned long long)el->count);
}

/* A list's length: an integer no larger than the bytes left can hold. */
static mb_result read_list_length(ply_state *s, const ply_element *el, uint64_t r, const ply_prop *pr, uint64_t *k)
{
    double v;
    int bad;
    if (!read_value(&s->body, pr->count_type, &v, &bad))
        return value_error(s, el, r, bad);
    if (v < 0 || v != floor(v))
        return body_error(s, "malformed PLY: %s %llu has a list length of %g", el->name, (unsigned long long)r, v);
    uint64_t per = s->body.binary ? type_size(pr->type) : 2;
    uint64_t left = (uint64_t)(s->body.end - s->body.p);
    if (v > (double)(left / per + 1))
        return body_error(s, "truncated PLY: %s %llu claims %.0f list entries, more than the file holds", el->name,
                          (unsigned long long)r, v);
    *k = (uint64_t)v;
    return MB_OK;
}

static mb_result push_triangle(ply_state *s, uint32_t a, uint32_t b, uint32_t c, const float *uv)
{
    uint32_t *t = mb_grow_push(&s->tris, 3 * sizeof(uint32_t), 1);
    if (!t)
        return mb_error_set(s->err, MB_ERR_NOMEM, "%s: out of memory", s->path);
    t[0] = a;
    t[1] = b;
    t[2] = c;
    if (uv || s->corner_uv.data) {
        size_t before = s->corner_uv.size;
        float *d = mb_grow_push(&s->corner_uv, 6 * sizeof(float), s->tris.size - before);
        if (!d)
            return mb_error_set(s->err, MB_ERR_NOMEM, "%s: out of memory", s->path);
        for (size_t i = 0; i < 6 * (s->tris.size - before); ++i)
            d[i] = NAN; /* earlier triangles of faces without texcoords */
        if (uv)
            memcpy(d + 6 * (s->tris.size - before - 1), uv, 6 * sizeof(float));
    }
    return MB_OK;
}

/* Vertex index v of record r: in range, or an error. */
static mb_result check_index(ply_state *s, const ply_element *el, uint64_t r, double v)
{
    if (v < 0 || v >= (double)s->nv || v != floor(v))
        return body_error(s, "%s %llu uses vertex index %.0f, out of range (%llu vertices)", el->kind == E_STRIPS ? "strip" : "face",
                          (unsigned long long)r, v, (unsigned long long)s->nv);
    return MB_OK;
}

static mb_result read_vertices(ply_state *s, const ply_element *el)
{
    mb_mesh *m = s->m;
    int has[R_COUNT] = {0};
    for (int i = 0; i < el->prop_count; ++i)
        has[el->props[i].role] = 1;
    if (!has[R_X] || !has[R_Y] || !has[R_Z])
        return mb_error_set(s->err, MB_ERR_INPUT, "%s: PLY vertices need x, y and z properties", s->path);
    size_t nv = (size_t)el->count;
    m->positions = malloc((nv ? nv : 1) * 3 * sizeof(double));
    if (has[R_NX] && has[R_NY] && has[R_NZ])
        m->normals = calloc(nv ? nv : 1, 3 * sizeof(float));
    if (has[R_RED] || has[R_GREEN] || has[R_BLUE])
        m->colors = malloc((nv ? nv : 1) * 4 * sizeof(float));
    if (has[R_U] && has[R_V])
        s->vertex_uv = malloc((nv ? nv : 1) * 2 * sizeof(float));
    if (!m->positions || (has[R_NX] && has[R_NY] && has[R_NZ] && !m->normals) ||
        ((has[R_RED] || has[R_GREEN] || has[R_BLUE]) && !m->colors) || (has[R_U] && has[R_V] && !s->vertex_uv))
        return mb_error_set(s->err, MB_ERR_NOMEM, "%s: out of memory for %zu vertices", s->path, nv);
    for (size_t r = 0; r < nv; ++r) {
        float color[4] = {1, 1, 1, 1};
        for (int i = 0; i < el->prop_count; ++i) {
            const ply_prop *pr = &el->props[i];
            double v;
            int bad;
            if (pr->count_type) { /* an unknown list of the vertex: skipped */
                uint64_t k;
                mb_result e = read_list_length(s, el, r, pr, &k);
                if (e != MB_OK)
                    return e;
                for (uint64_t j = 0; j < k; ++j)
                    if (!read_value(&s->body, pr->type, &v, &bad))
                        return value_error(s, el, r, bad);
                continue;
            }
            if (!read_value(&s->body, pr->type, &v, &bad))
                return value_error(s, el, r, bad);
            switch (pr->role) {
            case R_X: case R_Y: case R_Z: m->positions[3 * r + (pr->role - R_X)] = v; break;
            case R_NX: case R_NY: case R_NZ:
                if (m->normals)
                    m->normals[3 * r + (pr->role - R_NX)] = (float)v;
                break;
            case R_U: case R_V:
                if (s->vertex_uv)
                    s->vertex_uv[2 * r + (pr->role - R_U)] = (float)v;
                break;
            case R_RED: case R_GREEN: case R_BLUE: case R_ALPHA: {
                double c = type_is_float(pr->type) ? v : v / type_max(pr->type);
                color[pr->role - R_RED] = !(c > 0) ? 0.0f : c > 1 ? 1.0f : (float)c;
                break;
            }
            default: break;
            }
        }
        if (m->colors)
            memcpy(m->colors + 4 * r, color, sizeof color);
    }
    return MB_OK;
}

static mb_result read_faces(ply_state *s, const ply_element *el)
{
    int indices = 0;
    for (int i = 0; i < el->prop_count; ++i)
        indices += el->props[i].role == R_INDICES;
    if (indices != 1)
        return mb_error_set(s->err, MB_ERR_INPUT, "%s: PLY %s element needs one vertex_indices list", s->path, el->name);
    if (!mb_grow_reserve(&s->tris, 3 * sizeof(uint32_t), s->tris.size + (size_t)el->count))
        return mb_error_set(s->err, MB_ERR_NOMEM, "%s: out of memory for %llu faces", s->path,
                            (unsigned long long)el->count);
    for (uint64_t r = 0; r < el->count; ++r) {
        s->polygon.size = s->polygon_uv.size = 0;
        uint64_t texcoords = 0;
        for (int i = 0; i < el->prop_count; ++i) {
            const ply_prop *pr = &el->props[i];
            double v;
            int bad;
            uint64_t k = 1;
            if (pr->count_type) {
                mb_result e = read_list_length(s, el, r, pr, &k);
                if (e != MB_OK)
                    return e;
            }
            if (pr->role == R_INDICES && el->kind == E_FACE && k < 3)
                return body_error(s, "PLY face %llu has %llu corners (at least 3 needed)", (unsigned long long)r,
                                  (unsigned long long)k);
            if (pr->role == R_TEXCOORD)
                texcoords = k;
            for (uint64_t j = 0; j < k; ++j) {
                if (!read_value(&s->body, pr->type, &v, &bad))
                    return value_error(s, el, r, bad);
                if (pr->role == R_INDICES) {
                    if (!(el->kind == E_STRIPS && v == -1)) {
                        mb_result e = check_index(s, el, r, v);
                        if (e != MB_OK)
                            return e;
                    }
                    uint32_t *d = mb_grow_push(&s->polygon, sizeof(uint32_t), 1);
                    if (!d)
                        return mb_error_set(s->err, MB_ERR_NOMEM, "%s: out of memory", s->path);
                    *d = v < 0 ? UINT32_MAX : (uint32_t)v;
                } else if (pr->role == R_TEXCOORD) {
                    float *d = mb_grow_push(&s->polygon_uv, sizeof(float), 1);
                    if (!d)
                        return mb_error_set(s->err, MB_ERR_NOMEM, "%s: out of memory", s->path);
                    *d = (float)v;
                }
            }
        }
        const uint32_t *c = s->polygon.data;
        size_t k = s->polygon.size;
        if (el->kind == E_STRIPS) {
            /* triangle i of a strip is (s[i], s[i+1], s[i+2]), every other one reversed to keep
             * the winding */
            size_t run = 0;
            for (size_t j = 0; j < k; ++j) {
                if (c[j] == UINT32_MAX) {
                    run = 0;
                    continue;
                }
                if (++run >= 3) {
                    uint32_t a = c[j - 2], b = c[j - 1], d = c[j];
                    if (run % 2 == 0) {
                        uint32_t t = a;
                        a = b;
                        b = t;
                    }
                    if (a != b && b != d && a != d) {
                        mb_result e = push_triangle(s, a, b, d, NULL);
                        if (e != MB_OK)
                            return e;
                    }
                }
            }
            continue;
        }
        if (texcoords && texcoords != 2 * k)
            return body_error(s, "PLY face %llu has %llu texcoord values for %zu corners", (unsigned long long)r,
                              (unsigned long long)texcoords, k);
        const float *uv = texcoords ? s->polygon_uv.data : NULL;
        for (size_t j = 1; j + 1 < k; ++j) {
            float tuv[6];
            if (uv) {
                const size_t corner[3] = {0, j, j + 1};
                for (int q = 0; q < 3; ++q) {
                    tuv[2 * q] = uv[2 * corner[q]];
                    tuv[2 * q + 1] = uv[2 * corner[q] + 1];
                }
            }
            mb_result e = push_triangle(s, c[0], c[j], c[j + 1], uv ? tuv : NULL);
            if (e != MB_OK)
                return e;
        }
        s->m->polygons_split += k > 3;
    }
    return MB_OK;
}

static mb_result skip_element(ply_state *s, const ply_element *el)
{
    if (el->prop_count == 0) /* records of nothing take no bytes, however many are announced */
        return MB_OK;
    for (uint64_t r = 0; r < el->count; ++r)
        for (int i = 0; i < el->prop_count; ++i) {
            const ply_prop *pr = &el->props[i];
            uint64_t k = 1;
            double v;
            int bad;
            if (pr->count_type) {
                mb_result e = read_list_length(s, el, r, pr, &k);
                if (e != MB_OK)
                    return e;
            }
            if (s->body.binary) {
                uint64_t bytes = k * type_size(pr->type);
                if (bytes > (uint64_t)(s->body.end - s->body.p))
                    return value_error(s, el, r, 0);
                s->body.p += bytes;
                continue;
            }
            for (uint64_t j = 0; j < k; ++j)
                if (!read_value(&s->body, pr->type, &v, &bad))
                    return value_error(s, el, r, bad);
        }
    return MB_OK;
}

mb_result mb_ply_load(const char *path, const mb_load_options *opts, mb_mesh *out, mb_error *err)
{
    mb_mapped_file f;
    mb_result r = mb_reader_open(path, out, &f, err);
    if (r != MB_OK)
        return r;
    ply_header *h = malloc(sizeof *h);
    mb_mesh m;
    memset(&m, 0, sizeof m);
    ply_state s;
    memset(&s, 0, sizeof s);
    s.path = path;
    s.err = err;
    s.m = &m;
    s.body.loc = mb_c_locale_new();
    r = h ? parse_header(&f, path, h, err) : mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory", path);
    if (r == MB_OK) {
        s.h = h;
        s.body.p = f.data + h->body;
        s.body.end = f.data + f.size;
        s.body.binary = h->binary;
        s.body.big_endian = h->big_endian;
        s.body.line = h->body_line;
        int vertex = -1;
        for (int e = 0; e < h->element_count; ++e)
            if (h->elements[e].kind == E_VERTEX)
                vertex = e;
        if (vertex < 0)
            r = mb_error_set(err, MB_ERR_INPUT, "%s: PLY file has no vertex element", path);
        else if (h->elements[vertex].count >= UINT32_MAX)
            r = mb_error_set(err, MB_ERR_INPUT, "%s: %llu vertices exceed the 32-bit index limit", path,
                             (unsigned long long)h->elements[vertex].count);
        else
            s.nv = h->elements[vertex].count;
    }
    for (int e = 0; r == MB_OK && e < h->element_count; ++e) {
        const ply_element *el = &h->elements[e];
        uint64_t least = min_record_bytes(&s.body, el), left = (uint64_t)(s.body.end - s.body.p);
        if (least && el->count > (left + 1) / least) {
            r = mb_error_set(err, MB_ERR_INPUT, "%s: truncated PLY: %llu %s records need at least %llu bytes, %llu remain",
                             path, (unsigned long long)el->count, el->name,
                             (unsigned long long)(el->count * least > el->count ? el->count * least : UINT64_MAX),
                             (unsigned long long)left);
            break;
        }
        switch (el->kind) {
        case E_VERTEX: r = read_vertices(&s, el); break;
        case E_FACE: case E_STRIPS: r = read_faces(&s, el); break;
        default: r = skip_element(&s, el); break;
        }
    }
    if (r == MB_OK && h->face_color_line)
        mb_load_warn(opts, "%s: line %llu: face colours (red, green, blue of element face) are not read: only vertex "
                     "colours become vertex-color", path, (unsigned long long)h->face_color_line);
    if (r == MB_OK) {
        m.vertex_count = (size_t)s.nv;
        m.triangle_count = s.tris.size;
        m.indices = mb_grow_take(&s.tris, 3 * sizeof(uint32_t));
        if (!m.indices)
            r = mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory", path);
    }
    /* per-corner UVs: the face's texcoord where it had one, else the vertex's, flipped */
    if (r == MB_OK && (s.vertex_uv || s.corner_uv.data)) {
        size_t nt = m.triangle_count;
        float *uv = s.corner_uv.data ? s.corner_uv.data : malloc((nt ? nt : 1) * 6 * sizeof(float));
        if (s.corner_uv.data) {
            memset(&s.corner_uv, 0, sizeof s.corner_uv);
        } else if (uv) {
            for (size_t i = 0; i < 6 * nt; ++i)
                uv[i] = NAN;
        }
        if (!uv) {
            r = mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for UVs", path);
        } else {
            for (size_t c = 0; c < 3 * nt; ++c) {
                float *d = uv + 2 * c;
                if (isnan(d[0]) && isnan(d[1])) { /* no face texcoord: the vertex's UV, else 0 */
                    const float *vu = s.vertex_uv ? s.vertex_uv + 2 * (size_t)m.indices[c] : NULL;
                    d[0] = vu ? vu[0] : 0.0f;
                    d[1] = vu ? vu[1] : 0.0f;
                }
                d[1] = mb_flip_v(d[1]);
            }
            m.uvs = uv;
        }
    }
    free(s.vertex_uv);
    mb_grow_free(&s.tris);
    mb_grow_free(&s.corner_uv);
    mb_grow_free(&s.polygon);
    mb_grow_free(&s.polygon_uv);
    mb_c_locale_free(s.body.loc);
    free(h);
    mb_unmap_file(&f);
    return mb_reader_hand_over(r, &m, out);
}
