/* mesh_precheck.c - walks PLY and OFF files exactly the way OpenMesh 9's readers will read them,
 * and checks binary STL sizes (see mesh_precheck.h for why).
 *
 * The walk accepts a strict subset of each format: every construct it lets through is one that
 * OpenMesh reads correctly and in bounded time. Where OpenMesh's reader would drift out of step
 * with the file (a list property it reads as one scalar, a binary coordinate type it does not
 * consume, a number followed by junk in the same token), the file is refused with the reason,
 * rather than loaded as garbage. */
#define _POSIX_C_SOURCE 200809L
#include "mesh/mesh_precheck.h"

#include <inttypes.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>

/* ------------------------------------------------------------------ buffered input */

#define SCAN_BUF (1u << 16)

typedef struct scan {
    FILE *f;
    unsigned char *buf;
    size_t pos, len;
    uint64_t base; /* file offset of buf[0] */
    uint64_t size; /* file size */
} scan;

static int scan_open(scan *s, const char *path)
{
    memset(s, 0, sizeof *s);
    struct stat st;
    if (stat(path, &st) != 0)
        return 0;
    s->size = (uint64_t)st.st_size;
    s->f = fopen(path, "rb");
    s->buf = malloc(SCAN_BUF);
    if (!s->f || !s->buf) {
        if (s->f)
            fclose(s->f);
        free(s->buf);
        return 0;
    }
    return 1;
}

static void scan_close(scan *s)
{
    if (s->f)
        fclose(s->f);
    free(s->buf);
}

static uint64_t scan_offset(const scan *s) { return s->base + s->pos; }

static int scan_fill(scan *s)
{
    if (s->pos < s->len)
        return 1;
    s->base += s->len;
    s->pos = 0;
    s->len = fread(s->buf, 1, SCAN_BUF, s->f);
    return s->len > 0;
}

static int scan_get(scan *s) { return scan_fill(s) ? s->buf[s->pos++] : EOF; }

static int scan_read(scan *s, void *dst, size_t n)
{
    unsigned char *d = dst;
    while (n) {
        if (!scan_fill(s))
            return 0;
        size_t k = s->len - s->pos < n ? s->len - s->pos : n;
        memcpy(d, s->buf + s->pos, k);
        s->pos += k;
        d += k;
        n -= k;
    }
    return 1;
}

/* Skips n bytes; 0 if that passes the end of the file. */
static int scan_skip(scan *s, uint64_t n)
{
    uint64_t here = scan_offset(s);
    if (n > s->size - here)
        return 0;
    uint64_t target = here + n;
    if (target <= s->base + s->len) {
        s->pos = (size_t)(target - s->base);
        return 1;
    }
    if (fseeko(s->f, (off_t)target, SEEK_SET) != 0)
        return 0;
    s->base = target;
    s->pos = s->len = 0;
    return 1;
}

/* The characters operator>> skips (isspace in the "C" locale). */
static int is_space(int c) { return c == ' ' || c == '\t' || c == '\n' || c == '\v' || c == '\f' || c == '\r'; }

#define TOKEN_CAP 128

/* Next whitespace-separated token (at most TOKEN_CAP - 1 characters kept; *len is its full
 * length). The separator after it stays unread, as after operator>>. 0 at the end. */
static int scan_token(scan *s, char *tok, size_t *len)
{
    int c;
    do
        c = scan_get(s);
    while (c != EOF && is_space(c));
    if (c == EOF)
        return 0;
    size_t n = 0;
    while (c != EOF && !is_space(c)) {
        if (n + 1 < TOKEN_CAP)
            tok[n] = (char)c;
        ++n;
        c = scan_get(s);
    }
    tok[n + 1 < TOKEN_CAP ? n : TOKEN_CAP - 1] = '\0';
    *len = n;
    if (c != EOF)
        s->pos--; /* the separator was the last byte read from the current buffer */
    return 1;
}

/* What std::getline does after tokens: consume through the end of the line. */
static void scan_line_rest(scan *s)
{
    int c;
    while ((c = scan_get(s)) != EOF && c != '\n')
        ;
}

/* ------------------------------------------------------------------ numbers as operator>> reads them */

static int is_digit(char c) { return c >= '0' && c <= '9'; }

/* A whole token that operator>> into an integer reads completely and without overflow. Unsigned
 * targets take no sign: libstdc++ would wrap "-1" to 4294967295. */
static int int_token(const char *t, size_t len, int is_signed, long long lo, long long hi, long long *out)
{
    if (len == 0 || len >= TOKEN_CAP)
        return 0;
    size_t i = 0;
    int neg = 0;
    if (is_signed && (t[0] == '+' || t[0] == '-')) {
        neg = t[0] == '-';
        i = 1;
    }
    if (i == len)
        return 0;
    unsigned long long v = 0;
    for (; i < len; ++i) {
        if (!is_digit(t[i]) || v > (ULLONG_MAX - 9) / 10)
            return 0;
        v = 10 * v + (unsigned)(t[i] - '0');
    }
    if (v > (unsigned long long)LLONG_MAX)
        return 0;
    long long sv = neg ? -(long long)v : (long long)v;
    if (sv < lo || sv > hi)
        return 0;
    if (out)
        *out = sv;
    return 1;
}

/* A whole token that operator>> into a float reads completely: [+-]digits[.digits][e[+-]digits],
 * finite as a float (no "nan", "inf", hex, or trailing characters left for the next read). */
static int float_token(const char *t, size_t len)
{
    if (len == 0 || len >= TOKEN_CAP)
        return 0;
    size_t i = 0, digits = 0;
    if (t[i] == '+' || t[i] == '-')
        ++i;
    for (; i < len && is_digit(t[i]); ++i)
        ++digits;
    if (i < len && t[i] == '.')
        for (++i; i < len && is_digit(t[i]); ++i)
            ++digits;
    if (!digits)
        return 0;
    if (i < len && (t[i] == 'e' || t[i] == 'E')) {
        ++i;
        if (i < len && (t[i] == '+' || t[i] == '-'))
            ++i;
        size_t e = 0;
        for (; i < len && is_digit(t[i]); ++i)
            ++e;
        if (!e)
            return 0;
    }
    /* only an exponent or a very long mantissa can overflow a float: skip strtof otherwise */
    return i == len && ((len < 38 && !memchr(t, 'e', len) && !memchr(t, 'E', len)) || isfinite(strtof(t, NULL)));
}

static mb_result fail(mb_error *err, const char *path, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

static mb_result fail(mb_error *err, const char *path, const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return mb_error_set(err, MB_ERR_INPUT, "%s: %s", path, msg);
}

/* ------------------------------------------------------------------ PLY */

typedef enum ply_type {
    PLY_NONE = 0, PLY_INT8, PLY_UINT8, PLY_INT16, PLY_UINT16, PLY_INT32, PLY_UINT32, PLY_FLOAT32, PLY_FLOAT64
} ply_type;

/* How OpenMesh's reader treats a property (see PLYReader.cc). */
typedef enum ply_role {
    ROLE_OTHER = 0, /* skipped: one token (ASCII) or the scalar's size (binary) */
    ROLE_FLOAT,     /* coordinates, normals, texcoords: read as float */
    ROLE_COLOR,     /* read as float for float32 types, else as an integer */
    ROLE_INDICES    /* the face's vertex list */
} ply_role;

typedef struct ply_prop {
    int is_list;
    ply_type count_type, type;
    ply_role role;
    char name[64];
} ply_prop;

#define PLY_MAX_ELEMENTS 16
#define PLY_MAX_PROPS 32

typedef struct ply_element {
    char name[64];
    uint64_t count;
    int prop_count;
    ply_prop props[PLY_MAX_PROPS];
} ply_element;

typedef struct ply_header {
    int binary, big_endian;
    int element_count;
    ply_element elements[PLY_MAX_ELEMENTS];
} ply_header;

static ply_type ply_type_of(const char *t)
{
    static const struct { const char *name; ply_type type; } names[] = {
        {"char", PLY_INT8},     {"int8", PLY_INT8},     {"uchar", PLY_UINT8},    {"uint8", PLY_UINT8},
        {"short", PLY_INT16},   {"int16", PLY_INT16},   {"ushort", PLY_UINT16},  {"uint16", PLY_UINT16},
        {"int", PLY_INT32},     {"int32", PLY_INT32},   {"uint", PLY_UINT32},    {"uint32", PLY_UINT32},
        {"float", PLY_FLOAT32}, {"float32", PLY_FLOAT32}, {"double", PLY_FLOAT64}, {"float64", PLY_FLOAT64},
    };
    for (size_t i = 0; i < sizeof names / sizeof names[0]; ++i)
        if (!strcmp(t, names[i].name))
            return names[i].type;
    return PLY_NONE;
}

static int ply_size(ply_type t)
{
    static const int sizes[] = {0, 1, 1, 2, 2, 4, 4, 4, 8};
    return sizes[t];
}

static int ply_is_float(ply_type t) { return t == PLY_FLOAT32 || t == PLY_FLOAT64; }

static int name_in(const char *name, const char *const *list)
{
    for (; *list; ++list)
        if (!strcmp(name, *list))
            return 1;
    return 0;
}

static const char *const ply_keywords[] = {"ply", "format", "comment", "element", "property", "end_header", NULL};

/* Splits a header line into at most 8 tokens (pointers into line, which is modified). */
static int split(char *line, char **tok, int max)
{
    int n = 0;
    char *p = line;
    while (*p) {
        while (*p && is_space((unsigned char)*p))
            *p++ = '\0';
        if (!*p)
            break;
        if (n == max)
            return max + 1;
        tok[n++] = p;
        while (*p && !is_space((unsigned char)*p))
            ++p;
    }
    return n;
}

/* Reads one header line (without its newline) into line; returns 0 at the end of the file or
 * when the line is too long. *had_cr tells whether it ended with "\r\n". */
static int header_line(scan *s, char *line, size_t cap, int *had_cr)
{
    size_t n = 0;
    int c;
    while ((c = scan_get(s)) != EOF && c != '\n') {
        if (n + 1 >= cap)
            return 0;
        line[n++] = (char)c;
    }
    if (c == EOF)
        return 0;
    *had_cr = n > 0 && line[n - 1] == '\r';
    if (*had_cr)
        --n;
    line[n] = '\0';
    return 1;
}

/* Strict PLY header: one construct per line, exact token counts, and for binary files
 * "end_header" directly after the previous line, because OpenMesh seeks to 12 (14 after CRLF)
 * bytes past the previous token instead of finding the body. */
static mb_result ply_parse_header(scan *s, const char *path, ply_header *h, mb_error *err)
{
    static const char *const vertex_float[] = {"x", "y", "z", "nx", "ny", "nz", "u", "v", "s", "t", NULL};
    static const char *const vertex_color[] = {"red", "green", "blue", "diffuse_red", "diffuse_green",
                                               "diffuse_blue", "alpha", NULL};
    static const char *const face_color[] = {"red", "green", "blue", "alpha", NULL};
    char line[4096];
    char *tok[9];
    int line_no = 0, cr = 0, prev_cr = 0, have_format = 0, prev_comment = 0, prev_ends_in_space = 0;
    memset(h, 0, sizeof *h);
    for (;;) {
        if (scan_offset(s) > (1u << 20))
            return fail(err, path, "malformed PLY header (no end_header in the first MiB)");
        if (!header_line(s, line, sizeof line, &cr))
            return line_no == 0 ? fail(err, path, "not a PLY file (no 'ply' magic)")
                                : fail(err, path, "malformed PLY header (no end_header, or a line over 4 KiB)");
        ++line_no;
        size_t raw_len = strlen(line);
        int ends_in_space = raw_len > 0 && is_space((unsigned char)line[raw_len - 1]);
        int n = split(line, tok, 8);
        int comment = 0;
        if (line_no == 1) {
            if (n != 1 || (strcmp(tok[0], "ply") && strcmp(tok[0], "PLY")))
                return fail(err, path, "not a PLY file (no 'ply' magic)");
            continue;
        }
        if (n == 0)
            return fail(err, path, "malformed PLY header (line %d is empty)", line_no);
        if (!have_format) {
            /* an unreadable version would leave OpenMesh's header loop spinning on a failed stream */
            if (n != 3 || strcmp(tok[0], "format") || !float_token(tok[2], strlen(tok[2])))
                return fail(err, path, "malformed PLY header (line %d: expected 'format <type> 1.0')", line_no);
            if (!strcmp(tok[1], "ascii"))
                h->binary = 0;
            else if (!strcmp(tok[1], "binary_little_endian"))
                h->binary = 1;
            else if (!strcmp(tok[1], "binary_big_endian"))
                h->binary = h->big_endian = 1;
            else
                return fail(err, path, "malformed PLY header (unknown format '%s')", tok[1]);
            have_format = 1;
        } else if (!strcmp(tok[0], "comment")) {
            comment = 1;
        } else if (!strcmp(tok[0], "element")) {
            long long count;
            if (n != 3 || !int_token(tok[2], strlen(tok[2]), 0, 0, UINT_MAX, &count))
                return fail(err, path, "malformed PLY header (line %d: expected 'element <name> <count>')", line_no);
            if (h->element_count == PLY_MAX_ELEMENTS)
                return fail(err, path, "PLY header has more than %d elements", PLY_MAX_ELEMENTS);
            for (int e = 0; e < h->element_count; ++e)
                if (!strcmp(h->elements[e].name, tok[1]))
                    return fail(err, path, "PLY header declares element '%s' twice", tok[1]);
            ply_element *el = &h->elements[h->element_count++];
            snprintf(el->name, sizeof el->name, "%s", tok[1]);
            el->count = (uint64_t)count;
        } else if (!strcmp(tok[0], "property")) {
            if (h->element_count == 0)
                return fail(err, path, "malformed PLY header (line %d: property before any element)", line_no);
            ply_element *el = &h->elements[h->element_count - 1];
            if (el->prop_count == PLY_MAX_PROPS)
                return fail(err, path, "PLY element '%s' has more than %d properties", el->name, PLY_MAX_PROPS);
            ply_prop *p = &el->props[el->prop_count];
            memset(p, 0, sizeof *p);
            const char *name;
            if (n == 5 && !strcmp(tok[1], "list")) {
                p->is_list = 1;
                /* OpenMesh accepts only these list count types. */
                if (strcmp(tok[2], "uchar") && strcmp(tok[2], "uint8") && strcmp(tok[2], "uint16") &&
                    strcmp(tok[2], "int"))
                    return fail(err, path, "PLY list count type '%s' is not supported (uchar, uint8, uint16, int)",
                                tok[2]);
                p->count_type = ply_type_of(tok[2]);
                p->type = ply_type_of(tok[3]);
                name = tok[4];
            } else if (n == 3) {
                p->type = ply_type_of(tok[1]);
                name = tok[2];
            } else {
                return fail(err, path, "malformed PLY header (line %d: expected 'property <type> <name>')", line_no);
            }
            if (p->type == PLY_NONE || name_in(name, ply_keywords))
                return fail(err, path, "malformed PLY header (line %d: bad property)", line_no);
            snprintf(p->name, sizeof p->name, "%s", name);
            if (!strcmp(el->name, "vertex"))
                p->role = p->is_list ? ROLE_OTHER
                          : name_in(name, vertex_float) ? ROLE_FLOAT
                          : name_in(name, vertex_color) ? ROLE_COLOR : ROLE_OTHER;
            else if (!strcmp(el->name, "face"))
                p->role = p->is_list ? (!strcmp(name, "vertex_indices") || !strcmp(name, "vertex_index") ? ROLE_INDICES
                                                                                                         : ROLE_OTHER)
                          : name_in(name, face_color) ? ROLE_COLOR : ROLE_OTHER;
            ++el->prop_count;
        } else if (!strcmp(tok[0], "end_header")) {
            if (n != 1)
                return fail(err, path, "malformed PLY header (text after end_header)");
            if (h->binary && (prev_comment || prev_ends_in_space || ends_in_space || raw_len != 10 || cr != prev_cr))
                return fail(err, path,
                            "binary PLY needs 'end_header' alone on the line right after the last element or "
                            "property line (OpenMesh would misread the data)");
            return MB_OK;
        } else {
            /* OpenMesh skips an unknown keyword token by token: fine unless a token is a keyword. */
            for (int i = 0; i < n && i < 8; ++i)
                if (name_in(tok[i], ply_keywords))
                    return fail(err, path, "malformed PLY header (line %d: unexpected '%s')", line_no, tok[i]);
        }
        prev_comment = comment;
        prev_ends_in_space = ends_in_space;
        prev_cr = cr;
    }
}

/* Reads an integer of PLY type t from a binary body. */
static int ply_read_int(scan *s, ply_type t, int big_endian, long long *out)
{
    unsigned char b[8];
    int n = ply_size(t);
    if (!scan_read(s, b, (size_t)n))
        return 0;
    uint64_t v = 0;
    for (int i = 0; i < n; ++i)
        v |= (uint64_t)b[big_endian ? n - 1 - i : i] << (8 * i);
    switch (t) {
    case PLY_INT8: *out = (int8_t)v; break;
    case PLY_INT16: *out = (int16_t)v; break;
    case PLY_INT32: *out = (int32_t)v; break;
    default: *out = (long long)v; break;
    }
    return 1;
}

static mb_result ply_walk(scan *s, const char *path, const ply_header *h, mb_mesh_file_facts *facts, mb_error *err)
{
    int vertex_el = -1, face_el = -1;
    for (int e = 0; e < h->element_count; ++e) {
        if (!strcmp(h->elements[e].name, "vertex"))
            vertex_el = e;
        else if (!strcmp(h->elements[e].name, "face"))
            face_el = e;
    }
    if (vertex_el < 0)
        return fail(err, path, "PLY file has no vertex element");
    if (face_el >= 0 && face_el < vertex_el)
        return fail(err, path, "PLY faces before vertices are not supported");
    const ply_element *ve = &h->elements[vertex_el];
    int xyz = 0, indices = 0;
    for (int i = 0; i < ve->prop_count; ++i) {
        const char *n = ve->props[i].name;
        xyz += !strcmp(n, "x") + 2 * !strcmp(n, "y") + 4 * !strcmp(n, "z");
        facts->may_have_normals |= !strcmp(n, "nx") || !strcmp(n, "ny") || !strcmp(n, "nz");
        facts->may_have_uvs |= !strcmp(n, "u") || !strcmp(n, "v") || !strcmp(n, "s") || !strcmp(n, "t");
        facts->may_have_colors |= ve->props[i].role == ROLE_COLOR;
    }
    if (xyz != 7)
        return fail(err, path, "PLY vertices need one x, one y and one z property");
    facts->counts_known = 1;
    facts->vertices = ve->count;
    facts->faces = face_el >= 0 ? h->elements[face_el].count : 0;

    /* OpenMesh reads elements in order and stops after the faces. */
    int last = face_el >= 0 ? face_el : h->element_count - 1;
    for (int e = 0; e <= last; ++e) {
        const ply_element *el = &h->elements[e];
        for (int i = 0; i < el->prop_count; ++i) {
            const ply_prop *p = &el->props[i];
            if (p->is_list && p->role != ROLE_INDICES)
                return fail(err, path, "PLY list property '%s' of element '%s' is not supported", p->name, el->name);
            if (p->role == ROLE_COLOR && p->type == PLY_FLOAT64)
                return fail(err, path, "PLY double-precision colour '%s' is not supported", p->name);
            if (h->binary && p->role == ROLE_FLOAT && !ply_is_float(p->type))
                return fail(err, path, "binary PLY property '%s' must be float or double", p->name);
            if (h->binary && p->role == ROLE_INDICES && ply_is_float(p->type))
                return fail(err, path, "binary PLY vertex indices must be integers");
            indices += p->role == ROLE_INDICES;
        }
    }
    if (face_el >= 0 && indices != 1)
        return fail(err, path, "PLY faces need exactly one vertex_indices list");

    char tok[TOKEN_CAP];
    size_t len;
    for (int e = 0; e <= last; ++e) {
        const ply_element *el = &h->elements[e];
        /* Binary elements of scalars only have a fixed size: skip them whole. */
        uint64_t record = 0;
        int fixed = h->binary;
        for (int i = 0; i < el->prop_count; ++i) {
            fixed &= !el->props[i].is_list;
            record += (uint64_t)ply_size(el->props[i].type);
        }
        if (fixed) {
            if (record && el->count > (s->size - scan_offset(s)) / record)
                return fail(err, path, "truncated binary PLY: %" PRIu64 " %s records need %" PRIu64
                            " bytes, %" PRIu64 " remain", el->count, el->name, el->count * record,
                            s->size - scan_offset(s));
            if (!scan_skip(s, el->count * record))
                return fail(err, path, "truncated binary PLY (in element '%s')", el->name);
            continue;
        }
        for (uint64_t r = 0; r < el->count; ++r)
            for (int i = 0; i < el->prop_count; ++i) {
                const ply_prop *p = &el->props[i];
                if (h->binary) {
                    if (!p->is_list) {
                        if (!scan_skip(s, (uint64_t)ply_size(p->type)))
                            return fail(err, path, "truncated binary PLY: %s %" PRIu64 " of %" PRIu64 " is incomplete",
                                        el->name, r, el->count);
                        continue;
                    }
                    long long k;
                    if (!ply_read_int(s, p->count_type, h->big_endian, &k))
                        return fail(err, path, "truncated binary PLY: %s %" PRIu64 " of %" PRIu64 " is incomplete",
                                    el->name, r, el->count);
                    if (k < 3)
                        return fail(err, path, "PLY face %" PRIu64 " has %lld corners (at least 3 needed)", r, k);
                    if ((uint64_t)k > (s->size - scan_offset(s)) / (uint64_t)ply_size(p->type))
                        return fail(err, path, "truncated binary PLY: face %" PRIu64 " of %" PRIu64
                                    " claims %lld corners, more than the file holds", r, el->count, k);
                    for (long long j = 0; j < k; ++j) {
                        long long idx;
                        if (!ply_read_int(s, p->type, h->big_endian, &idx))
                            return fail(err, path, "truncated binary PLY: face %" PRIu64 " is incomplete", r);
                        if (idx < 0 || (uint64_t)idx >= ve->count)
                            return fail(err, path, "face %" PRIu64 " uses vertex index %lld, out of range (%" PRIu64
                                        " vertices)", r, idx, ve->count);
                    }
                    facts->corners += (uint64_t)k;
                    continue;
                }
                /* ASCII: one operator>> per scalar, as OpenMesh reads them. */
                if (!scan_token(s, tok, &len))
                    return fail(err, path, "truncated PLY: %s %" PRIu64 " of %" PRIu64 " is incomplete", el->name, r,
                                el->count);
                int ok = 1;
                if (p->role == ROLE_FLOAT || (p->role == ROLE_COLOR && p->type == PLY_FLOAT32))
                    ok = float_token(tok, len);
                else if (p->role == ROLE_COLOR)
                    ok = int_token(tok, len, 1, INT_MIN, INT_MAX, NULL);
                if (!ok)
                    return fail(err, path, "malformed PLY: %s %" PRIu64 " property '%s' is '%s', not a number", el->name,
                                r, p->name, tok);
                if (p->role != ROLE_INDICES)
                    continue;
                long long k;
                if (!int_token(tok, len, 0, 0, UINT_MAX, &k))
                    return fail(err, path, "malformed PLY: face %" PRIu64 " corner count '%s'", r, tok);
                if (k < 3)
                    return fail(err, path, "PLY face %" PRIu64 " has %lld corners (at least 3 needed)", r, k);
                for (long long j = 0; j < k; ++j) {
                    long long idx;
                    if (!scan_token(s, tok, &len))
                        return fail(err, path, "truncated PLY: face %" PRIu64 " of %" PRIu64 " is incomplete", r,
                                    el->count);
                    if (!int_token(tok, len, 0, 0, UINT_MAX, &idx))
                        return fail(err, path, "malformed PLY: face %" PRIu64 " vertex index '%s'", r, tok);
                    if ((uint64_t)idx >= ve->count)
                        return fail(err, path, "face %" PRIu64 " uses vertex index %lld, out of range (%" PRIu64
                                    " vertices)", r, idx, ve->count);
                }
                facts->corners += (uint64_t)k;
            }
    }
    return MB_OK;
}

static mb_result check_ply(const char *path, mb_mesh_file_facts *facts, mb_error *err)
{
    scan s;
    if (!scan_open(&s, path))
        return fail(err, path, "cannot open");
    ply_header *h = calloc(1, sizeof *h);
    mb_result r = h ? ply_parse_header(&s, path, h, err)
                    : mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory checking the file", path);
    if (r == MB_OK) {
        facts->binary = h->binary;
        r = ply_walk(&s, path, h, facts, err);
    }
    free(h);
    scan_close(&s);
    return r;
}

/* ------------------------------------------------------------------ OFF */

static mb_result check_off(const char *path, mb_mesh_file_facts *facts, mb_error *err)
{
    scan s;
    if (!scan_open(&s, path))
        return fail(err, path, "cannot open");
    mb_result r = MB_OK;
    char line[4096], *tok[4];
    int cr;
    int n = header_line(&s, line, sizeof line, &cr) ? split(line, tok, 3) : 0;
    /* OpenMesh's magic: [ST][C][N][4][n]OFF, then optionally BINARY; the counts follow on the
     * next line (the reader discards the rest of the first line). */
    const char *m = n > 0 ? tok[0] : "";
    int st = 0, c = 0, nrm = 0;
    if (!strncmp(m, "ST", 2))
        st = 1, m += 2;
    if (*m == 'C')
        c = 1, ++m;
    if (*m == 'N')
        nrm = 1, ++m;
    char tokbuf[TOKEN_CAP];
    size_t len;
    long long counts[3];
    if (n == 0 || strcmp(m, "OFF")) {
        r = fail(err, path, !strcmp(m, "4OFF") || !strcmp(m, "nOFF") ? "4OFF and nOFF files are not supported"
                                                                      : "not an OFF file (no OFF magic)");
    } else if (n > 1 && !strcmp(tok[1], "BINARY")) {
        r = fail(err, path, "binary OFF files are not supported");
    } else if (n > 1) {
        r = fail(err, path, "OFF counts on the first line are not supported (put them on the next line)");
    }
    for (int i = 0; r == MB_OK && i < 3; ++i) {
        if (!scan_token(&s, tokbuf, &len))
            r = fail(err, path, "truncated OFF (no vertex, face and edge counts)");
        else if (tokbuf[0] == '#')
            r = fail(err, path, "OFF comments before the vertex and face counts are not supported");
        else if (!int_token(tokbuf, len, 0, 0, UINT_MAX, &counts[i]))
            r = fail(err, path, "malformed OFF header (count '%s')", tokbuf);
    }
    if (r == MB_OK) {
        facts->counts_known = 1;
        facts->vertices = (uint64_t)counts[0];
        facts->faces = (uint64_t)counts[1];
        facts->may_have_normals = nrm;
        facts->may_have_colors = c;
        facts->may_have_uvs = st;
    }
    /* Vertices: coordinates (and normals) by operator>>, then the rest of the line holds the
     * colour and texcoords, parsed apart from the stream. */
    for (uint64_t v = 0; r == MB_OK && v < facts->vertices; ++v) {
        for (int k = 0; r == MB_OK && k < (nrm ? 6 : 3); ++k) {
            if (!scan_token(&s, tokbuf, &len))
                r = fail(err, path, "truncated OFF: vertex %" PRIu64 " of %" PRIu64 " is incomplete", v,
                         facts->vertices);
            else if (!float_token(tokbuf, len))
                r = fail(err, path, "malformed OFF: vertex %" PRIu64 " value '%s' is not a number", v, tokbuf);
        }
        if (r == MB_OK)
            scan_line_rest(&s);
    }
    for (uint64_t f = 0; r == MB_OK && f < facts->faces; ++f) {
        long long k = 0, idx;
        if (!scan_token(&s, tokbuf, &len))
            r = fail(err, path, "truncated OFF: the file ends before face %" PRIu64 " of %" PRIu64, f, facts->faces);
        else if (!int_token(tokbuf, len, 0, 0, UINT_MAX, &k))
            r = fail(err, path, "malformed OFF: face %" PRIu64 " corner count '%s'", f, tokbuf);
        else if (k < 3)
            r = fail(err, path, "OFF face %" PRIu64 " has %lld corners (at least 3 needed)", f, k);
        for (long long j = 0; r == MB_OK && j < k; ++j) {
            if (!scan_token(&s, tokbuf, &len))
                r = fail(err, path, "truncated OFF: face %" PRIu64 " of %" PRIu64 " is incomplete", f, facts->faces);
            else if (!int_token(tokbuf, len, 0, 0, UINT_MAX, &idx))
                r = fail(err, path, "malformed OFF: face %" PRIu64 " vertex index '%s'", f, tokbuf);
            else if ((uint64_t)idx >= facts->vertices)
                r = fail(err, path, "face %" PRIu64 " uses vertex index %lld, out of range (%" PRIu64 " vertices)", f,
                         idx, facts->vertices);
        }
        if (r == MB_OK) {
            facts->corners += (uint64_t)k;
            if (c)
                scan_line_rest(&s); /* the face colour */
        }
    }
    scan_close(&s);
    return r;
}

/* ------------------------------------------------------------------ OBJ */

/* OpenMesh's OBJ reader asserts (and aborts) on a face corner without a vertex index ("/1"),
 * silently skips a "v" line it cannot parse (shifting every later index), and reads a
 * half-numeric component such as "2x" as whatever it read last. So: every "v" line has three
 * numbers, and every face corner is v, v/t, v//n or v/t/n with non-zero integers. */
static int obj_component(const char *t, size_t len, int may_be_empty)
{
    if (len == 0)
        return may_be_empty;
    long long v;
    return int_token(t, len, 1, INT_MIN, INT_MAX, &v) && v != 0;
}

static mb_result check_obj(const char *path, mb_mesh_file_facts *facts, mb_error *err)
{
    scan s;
    if (!scan_open(&s, path))
        return fail(err, path, "cannot open");
    size_t cap = 1 << 12, max_line = (size_t)1 << 26;
    char *line = malloc(cap);
    mb_result r = line ? MB_OK : mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory checking the file", path);
    uint64_t line_no = 0;
    int more = 1;
    while (r == MB_OK && more) {
        size_t n = 0;
        int c;
        while ((c = scan_get(&s)) != EOF && c != '\n') {
            if (n + 1 >= cap) {
                char *grown = cap < max_line ? realloc(line, cap * 2) : NULL;
                if (!grown) {
                    r = fail(err, path, "OBJ line %" PRIu64 " is too long", line_no + 1);
                    break;
                }
                line = grown;
                cap *= 2;
            }
            line[n++] = (char)c;
        }
        more = c != EOF;
        ++line_no;
        if (r != MB_OK)
            break;
        line[n] = '\0';
        char *p = line;
        while (*p && is_space((unsigned char)*p))
            ++p;
        int is_v = p[0] == 'v' && is_space((unsigned char)p[1]);
        int is_f = p[0] == 'f' && is_space((unsigned char)p[1]);
        if (!is_v && !is_f)
            continue;
        p += 2;
        int count = 0;
        while (r == MB_OK) {
            while (*p && is_space((unsigned char)*p))
                ++p;
            if (!*p)
                break;
            char *t = p;
            while (*p && !is_space((unsigned char)*p))
                ++p;
            size_t len = (size_t)(p - t);
            ++count;
            if (is_v) {
                if (count <= 3 && !float_token(t, len))
                    r = fail(err, path, "malformed OBJ: line %" PRIu64 " has a vertex coordinate '%.*s' that is not a number",
                             line_no, (int)(len < 40 ? len : 40), t);
                continue;
            }
            /* face corner: up to three '/'-separated components, the first one required */
            const char *comp[3];
            size_t clen[3] = {0, 0, 0};
            int nc = 0;
            const char *q = t, *end = t + len;
            while (nc < 4) {
                const char *slash = memchr(q, '/', (size_t)(end - q));
                const char *stop = slash ? slash : end;
                if (nc < 3) {
                    comp[nc] = q;
                    clen[nc] = (size_t)(stop - q);
                }
                ++nc;
                if (!slash)
                    break;
                q = slash + 1;
            }
            if (nc > 3 || !obj_component(comp[0], clen[0], 0) || (nc > 1 && !obj_component(comp[1], clen[1], 1)) ||
                (nc > 2 && !obj_component(comp[2], clen[2], 1)))
                r = fail(err, path, "malformed OBJ: line %" PRIu64 " has a face corner '%.*s' (expected v, v/t, v//n or v/t/n)",
                         line_no, (int)(len < 40 ? len : 40), t);
        }
        if (r == MB_OK && is_v && count < 3)
            r = fail(err, path, "malformed OBJ: line %" PRIu64 " is a vertex with fewer than 3 coordinates", line_no);
        if (is_v)
            ++facts->vertices;
        else if (count >= 3) {
            ++facts->faces;
            facts->corners += (uint64_t)count;
        }
    }
    free(line);
    scan_close(&s);
    return r;
}

/* ------------------------------------------------------------------ STL */

/* Binary STL is exactly 84 + 50 n bytes. OpenMesh takes any other size for ASCII and then reads
 * nothing from a truncated binary file, so decide here what the file is. */
static mb_result check_stl(const char *path, mb_error *err)
{
    scan s;
    if (!scan_open(&s, path))
        return fail(err, path, "cannot open");
    unsigned char head[84];
    size_t got = fread(head, 1, sizeof head, s.f);
    uint64_t size = s.size;
    scan_close(&s);
    size_t p = 0;
    while (p < got && is_space(head[p]))
        ++p;
    int solid = got - p >= 5 && !memcmp(head + p, "solid", 5);
    if (got < 84)
        return solid ? MB_OK : fail(err, path, "truncated binary STL (shorter than its 84-byte header)");
    uint32_t n = (uint32_t)head[80] | (uint32_t)head[81] << 8 | (uint32_t)head[82] << 16 | (uint32_t)head[83] << 24;
    uint64_t expected = 84u + 50u * (uint64_t)n;
    if (size == expected || solid)
        return MB_OK;
    return fail(err, path, "%s binary STL: %u triangles need %" PRIu64 " bytes, the file has %" PRIu64,
                size < expected ? "truncated" : "malformed", n, expected, size);
}

mb_result mb_mesh_file_check(const char *path, mb_mesh_format format, mb_mesh_file_facts *facts, mb_error *err)
{
    memset(facts, 0, sizeof *facts);
    switch (format) {
    case MB_MESH_FORMAT_PLY:
        return check_ply(path, facts, err);
    case MB_MESH_FORMAT_OFF:
        return check_off(path, facts, err);
    case MB_MESH_FORMAT_STL:
        return check_stl(path, err);
    case MB_MESH_FORMAT_OBJ:
        facts->may_have_normals = facts->may_have_colors = facts->may_have_uvs = 1;
        return check_obj(path, facts, err);
    default:
        facts->may_have_normals = facts->may_have_colors = facts->may_have_uvs = 1;
        return MB_OK;
    }
}
