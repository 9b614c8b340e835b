/* load_off.c - OFF (Geomview / Princeton) straight into mb_mesh.
 *
 * Header: [ST][C][N]OFF, after any blank and '#' comment lines; the vertex, face and optional
 * edge counts follow on the same line or the next non-comment line (ModelNet's "OFF1234 567 0",
 * the counts glued to the keyword, too). Comments may follow '#' on any line. Then one vertex
 * per line: x y z, then nx ny nz (N), then a colour (C: 3 or 4 components, or none: integers
 * 0..255, or floats 0..1 when any component is written with a point or exponent), then s t (ST); and one face per line: k i1 .. ik, then an optional face
 * colour that is not read (a warning names the first face that has one, and how many do). 4OFF,
 * nOFF and binary OFF are refused by name. */
#define _POSIX_C_SOURCE 200809L
#include "mesh/mesh_format.h"
#include "mesh/reader.h"

#include <math.h>
#include <stdio.h>

/* Lines with their '#' comments removed; blank ones skipped. */
typedef struct off_lines {
    const char *p, *end;
    uint64_t line;           /* number of the current line */
    const char *begin, *stop; /* the current line's content */
} off_lines;

static int next_line(off_lines *c)
{
    while (c->p < c->end) {
        const char *eol = memchr(c->p, '\n', (size_t)(c->end - c->p));
        if (!eol)
            eol = c->end;
        ++c->line;
        const char *b = c->p, *hash = memchr(b, '#', (size_t)(eol - b));
        const char *s = hash ? hash : eol;
        c->p = eol < c->end ? eol + 1 : eol;
        while (b < s && mb_is_blank(*b))
            ++b;
        if (b < s) {
            c->begin = b;
            c->stop = s;
            return 1;
        }
    }
    return 0;
}

/* Next token of the current line: [*t, returned) or NULL at its end. */
static const char *next_token(off_lines *c, const char **t)
{
    const char *p = c->begin;
    while (p < c->stop && mb_is_blank(*p))
        ++p;
    if (p == c->stop)
        return NULL;
    *t = p;
    while (p < c->stop && !mb_is_blank(*p))
        ++p;
    c->begin = p;
    return p;
}

/* Reads every number left on the line (at most max; more is -2; a non-number is -1). is_int
 * (when not NULL) tells which tokens were written as integers. */
static int line_numbers(off_lines *c, locale_t loc, double *x, int *is_int, int max)
{
    int n = 0;
    const char *t, *e;
    while ((e = next_token(c, &t)) != NULL) {
        if (n == max)
            return -2;
        const char *q = mb_parse_double(t, e, loc, &x[n]);
        if (q != e || !isfinite(x[n]))
            return -1;
        if (is_int)
            is_int[n] = !memchr(t, '.', (size_t)(e - t)) && !memchr(t, 'e', (size_t)(e - t)) &&
                        !memchr(t, 'E', (size_t)(e - t));
        ++n;
    }
    return n;
}

mb_result mb_off_load(const char *path, const mb_load_options *opts, mb_mesh *out, mb_error *err)
{
    mb_mapped_file f;
    mb_result r = mb_reader_open(path, out, &f, err);
    if (r != MB_OK)
        return r;
    locale_t loc = mb_c_locale_new();
    mb_mesh m;
    memset(&m, 0, sizeof m);
    float *vertex_uv = NULL;
    mb_grow tris = {0};
    off_lines c = {f.data, f.data + f.size, 0, NULL, NULL};
    int st = 0, color = 0, normal = 0;
    long long counts[3] = {0, 0, 0};
    int ncounts = 0;
    const char *t, *e;

    if (!next_line(&c) || !(e = next_token(&c, &t))) {
        r = mb_error_set(err, MB_ERR_INPUT, "%s: not an OFF file (no OFF keyword)", path);
    } else {
        const char *k = t;
        if (e - k >= 2 && k[0] == 'S' && k[1] == 'T')
            st = 1, k += 2;
        if (k < e && *k == 'C')
            color = 1, ++k;
        if (k < e && *k == 'N')
            normal = 1, ++k;
        if (k < e && (*k == '4' || *k == 'n'))
            r = mb_read_error_at(err, path, c.line, "4OFF and nOFF (higher-dimensional) files are not supported");
        else if (e - k < 3 || memcmp(k, "OFF", 3))
            r = mb_error_set(err, MB_ERR_INPUT, "%s: not an OFF file (no OFF keyword)", path);
        else if (e - k > 3) { /* "OFF1234": the first count glued on */
            const char *q = mb_parse_int(k + 3, e, &counts[0]);
            if (q != e)
                r = mb_error_set(err, MB_ERR_INPUT, "%s: not an OFF file (no OFF keyword)", path);
            ncounts = 1;
        }
    }
    /* counts: the rest of this line, or the next line */
    for (int pass = 0; r == MB_OK && pass < 2 && ncounts < 2; ++pass) {
        if (pass == 1 && !next_line(&c)) {
            r = mb_error_set(err, MB_ERR_INPUT, "%s: truncated OFF (no vertex and face counts)", path);
            break;
        }
        while (r == MB_OK && (e = next_token(&c, &t)) != NULL) {
            if (ncounts == 0 && pass == 0 && e - t == 6 && !memcmp(t, "BINARY", 6))
                r = mb_read_error_at(err, path, c.line, "binary OFF files are not supported");
            else if (ncounts == 3 || mb_parse_int(t, e, &counts[ncounts]) != e || counts[ncounts] < 0)
                r = mb_read_error_at(err, path, c.line, "malformed OFF header (expected vertex, face and edge counts)");
            else
                ++ncounts;
        }
    }
    uint64_t nv = (uint64_t)counts[0], nf = (uint64_t)counts[1];
    uint64_t left = (uint64_t)(c.end - c.p);
    if (r == MB_OK && ncounts < 2)
        r = mb_read_error_at(err, path, c.line, "malformed OFF header (expected vertex, face and edge counts)");
    else if (r == MB_OK && nv >= UINT32_MAX)
        r = mb_error_set(err, MB_ERR_INPUT, "%s: %llu vertices exceed the 32-bit index limit", path,
                         (unsigned long long)nv);
    else if (r == MB_OK && (nv > (left + 1) / 6 || nf > (left + 1) / 8 || 6 * nv + 8 * nf > left + 1))
        r = mb_error_set(err, MB_ERR_INPUT,
                         "%s: truncated OFF: %llu vertices and %llu faces announced, but only %llu bytes follow", path,
                         (unsigned long long)nv, (unsigned long long)nf, (unsigned long long)left);
    if (r == MB_OK) {
        size_t n = (size_t)nv ? (size_t)nv : 1;
        m.positions = malloc(n * 3 * sizeof(double));
        m.normals = normal ? malloc(n * 3 * sizeof(float)) : NULL;
        m.colors = color ? malloc(n * 4 * sizeof(float)) : NULL;
        vertex_uv = st ? malloc(n * 2 * sizeof(float)) : NULL;
        if (!m.positions || (normal && !m.normals) || (color && !m.colors) || (st && !vertex_uv) ||
            !mb_grow_reserve(&tris, 3 * sizeof(uint32_t), (size_t)nf))
            r = mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for %llu vertices", path, (unsigned long long)nv);
    }
    const int fixed = 3 + 3 * normal + 2 * st;
    for (uint64_t v = 0; r == MB_OK && v < nv; ++v) {
        if (!next_line(&c)) {
            r = mb_error_set(err, MB_ERR_INPUT, "%s: truncated OFF: the file ends at vertex %llu of %llu", path,
                             (unsigned long long)v, (unsigned long long)nv);
            break;
        }
        double x[16];
        int is_int[16];
        int n = line_numbers(&c, loc, x, is_int, 16);
        int ncolor = n - fixed;
        if (n == -1) {
            r = mb_read_error_at(err, path, c.line, "vertex %llu has a value that is not a finite number",
                                 (unsigned long long)v);
        } else if (n < fixed || (color ? ncolor != 0 && ncolor != 3 && ncolor != 4 : ncolor != 0)) {
            r = mb_read_error_at(err, path, c.line, "vertex %llu has %s values (expected %d%s)", (unsigned long long)v,
                                 n == -2 ? "too many" : n < fixed ? "too few" : "the wrong number of", fixed,
                                 color ? " plus 0, 3 or 4 colour components" : "");
        } else {
            memcpy(m.positions + 3 * v, x, 3 * sizeof(double));
            if (normal)
                for (int k = 0; k < 3; ++k)
                    m.normals[3 * v + k] = (float)x[3 + k];
            if (color) {
                /* integers 0..255 unless some component is written as a float */
                const double *cx = x + 3 + 3 * normal;
                int integers = 1;
                for (int k = 0; k < ncolor; ++k)
                    integers &= is_int[3 + 3 * normal + k];
                float rgba[4] = {1, 1, 1, 1};
                for (int k = 0; k < ncolor; ++k) {
                    double cv = integers ? cx[k] / 255.0 : cx[k];
                    rgba[k] = !(cv > 0) ? 0.0f : cv > 1 ? 1.0f : (float)cv;
                }
                memcpy(m.colors + 4 * v, rgba, sizeof rgba);
            }
            if (st) {
                vertex_uv[2 * v] = (float)x[n - 2];
                vertex_uv[2 * v + 1] = (float)x[n - 1];
            }
        }
    }
    uint64_t colored_faces = 0, colored_line = 0; /* faces with a colour after their indices */
    for (uint64_t fi = 0; r == MB_OK && fi < nf; ++fi) {
        if (!next_line(&c)) {
            r = mb_error_set(err, MB_ERR_INPUT, "%s: truncated OFF: the file ends before face %llu of %llu", path,
                             (unsigned long long)fi, (unsigned long long)nf);
            break;
        }
        long long k = 0;
        if (!(e = next_token(&c, &t)) || mb_parse_int(t, e, &k) != e || k < 0) {
            r = mb_read_error_at(err, path, c.line, "face %llu has no corner count", (unsigned long long)fi);
            break;
        }
        if (k < 3) {
            r = mb_read_error_at(err, path, c.line, "OFF face %llu has %lld corners (at least 3 needed)",
                                 (unsigned long long)fi, k);
            break;
        }
        uint32_t first = 0, prev = 0;
        for (long long j = 0; r == MB_OK && j < k; ++j) {
            long long idx;
            if (!(e = next_token(&c, &t))) {
                r = mb_read_error_at(err, path, c.line,
                                     "truncated or malformed OFF: face %llu announces %lld corners, its line has %lld",
                                     (unsigned long long)fi, k, j);
            } else if (mb_parse_int(t, e, &idx) != e) {
                r = mb_read_error_at(err, path, c.line, "face %llu has a vertex index '%.*s' that is not an integer",
                                     (unsigned long long)fi, (int)(e - t < 40 ? e - t : 40), t);
            } else if (idx < 0 || (uint64_t)idx >= nv) {
                r = mb_read_error_at(err, path, c.line, "face %llu uses vertex index %lld, out of range (%llu vertices)",
                                     (unsigned long long)fi, idx, (unsigned long long)nv);
            } else if (j == 0) {
                first = (uint32_t)idx;
            } else {
                if (j >= 2) {
                    uint32_t *d = mb_grow_push(&tris, 3 * sizeof(uint32_t), 1);
                    if (!d) {
                        r = mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory", path);
                        break;
                    }
                    d[0] = first;
                    d[1] = prev;
                    d[2] = (uint32_t)idx;
                }
                prev = (uint32_t)idx;
            }
        }
        m.polygons_split += k > 3;
        if (r == MB_OK && next_token(&c, &t) && !colored_faces++)
            colored_line = c.line;
    }
    if (r == MB_OK && colored_faces)
        mb_load_warn(opts, "%s: line %llu: face colours are not read (%llu of %llu faces carry one): only vertex "
                     "colours (COFF) become vertex-color", path, (unsigned long long)colored_line,
                     (unsigned long long)colored_faces, (unsigned long long)nf);
    if (r == MB_OK) {
        m.vertex_count = (size_t)nv;
        m.triangle_count = tris.size;
        m.indices = mb_grow_take(&tris, 3 * sizeof(uint32_t));
        m.uvs = st ? malloc((m.triangle_count ? m.triangle_count : 1) * 6 * sizeof(float)) : NULL;
        if (!m.indices || (st && !m.uvs))
            r = mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory", path);
        for (size_t i = 0; r == MB_OK && st && i < 3 * m.triangle_count; ++i) {
            const float *vu = vertex_uv + 2 * (size_t)m.indices[i];
            m.uvs[2 * i] = vu[0];
            m.uvs[2 * i + 1] = mb_flip_v(vu[1]);
        }
    }
    free(vertex_uv);
    mb_grow_free(&tris);
    mb_c_locale_free(loc);
    mb_unmap_file(&f);
    return mb_reader_hand_over(r, &m, out);
}
