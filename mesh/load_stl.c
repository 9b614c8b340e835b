/* load_stl.c - STL (binary and ASCII) into mb_mesh, corners welded by exact position.
 *
 * A file of exactly 84 + 50 n bytes, n being the count at byte 80, is binary (even when it
 * starts with "solid", as some exporters write); any other file starting with "solid" is ASCII;
 * anything else is a truncated or malformed binary file. STL stores three positions per
 * triangle and no shared vertices, so corners at bit-identical positions become one vertex, in
 * order of first appearance (mb_weld_positions). Facet normals are not read: they describe
 * faces, and mb_mesh holds vertex normals. */
#define _POSIX_C_SOURCE 200809L
#include "mesh/reader.h"
#include "mesh/weld.h"

#include <math.h>

static uint32_t le32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static float le_float(const unsigned char *p)
{
    uint32_t u = le32(p);
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

/* ASCII STL: "vertex x y z" lines, three per facet; other keywords only delimit. */
static mb_result read_ascii(const mb_mapped_file *f, const char *path, mb_grow *corners, mb_error *err)
{
    locale_t loc = mb_c_locale_new();
    mb_result r = MB_OK;
    const char *p = f->data, *end = f->data + f->size;
    uint64_t line = 0;
    int in_facet = 0, facet_vertices = 0;
    while (p < end && r == MB_OK) {
        ++line;
        const char *eol = memchr(p, '\n', (size_t)(end - p));
        if (!eol)
            eol = end;
        while (p < eol && mb_is_blank(*p))
            ++p;
        const char *w = p;
        while (p < eol && !mb_is_blank(*p))
            ++p;
        size_t wl = (size_t)(p - w);
        if (wl == 5 && !memcmp(w, "facet", 5)) {
            if (in_facet)
                r = mb_read_error_at(err, path, line, "facet inside a facet (missing endfacet)");
            in_facet = 1;
            facet_vertices = 0;
        } else if (wl == 8 && !memcmp(w, "endfacet", 8)) {
            if (facet_vertices != 3)
                r = mb_read_error_at(err, path, line, "facet has %d vertices (3 needed)", facet_vertices);
            in_facet = 0;
        } else if (wl == 6 && !memcmp(w, "vertex", 6)) {
            double x[3];
            int n = 0;
            for (; n < 3; ++n) {
                while (p < eol && mb_is_blank(*p))
                    ++p;
                const char *q = mb_parse_double(p, eol, loc, &x[n]);
                if (!q || (q < eol && !mb_is_blank(*q)) || !isfinite(x[n]))
                    break;
                p = q;
            }
            double *d = n == 3 && in_facet && facet_vertices < 3 ? mb_grow_push(corners, 3 * sizeof(double), 1) : NULL;
            if (n != 3)
                r = mb_read_error_at(err, path, line, "vertex needs three finite numbers");
            else if (!in_facet || facet_vertices == 3)
                r = mb_read_error_at(err, path, line, "vertex outside a facet, or a fourth vertex in one");
            else if (!d)
                r = mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory", path);
            else {
                memcpy(d, x, sizeof x);
                ++facet_vertices;
            }
        }
        p = eol + 1;
    }
    if (r == MB_OK && in_facet)
        r = mb_error_set(err, MB_ERR_INPUT, "%s: truncated ASCII STL (the file ends inside a facet)", path);
    mb_c_locale_free(loc);
    return r;
}

mb_result mb_stl_load(const char *path, mb_mesh *out, mb_error *err)
{
    mb_mapped_file f;
    mb_result r = mb_reader_open(path, out, &f, err);
    if (r != MB_OK)
        return r;
    const unsigned char *b = (const unsigned char *)f.data;
    size_t lead = 0;
    while (lead < f.size && mb_is_space(f.data[lead]))
        ++lead;
    int solid = f.size - lead >= 5 && !memcmp(f.data + lead, "solid", 5);
    uint64_t n = f.size >= 84 ? le32(b + 80) : 0;
    mb_grow corners = {0};
    if (f.size >= 84 && f.size == 84 + 50 * n) {
        double *d = n ? mb_grow_push(&corners, 3 * sizeof(double), (size_t)(3 * n)) : NULL;
        if (!d && n)
            r = mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for %llu triangles", path, (unsigned long long)n);
        for (uint64_t t = 0; r == MB_OK && t < n; ++t)
            for (int k = 0; k < 9; ++k) /* skip the 12-byte facet normal */
                d[9 * t + k] = le_float(b + 84 + 50 * t + 12 + 4 * k);
    } else if (solid) {
        r = read_ascii(&f, path, &corners, err);
    } else if (f.size < 84) {
        r = mb_error_set(err, MB_ERR_INPUT, "%s: truncated binary STL (shorter than its 84-byte header)", path);
    } else {
        r = mb_error_set(err, MB_ERR_INPUT, "%s: %s binary STL: %llu triangles need %llu bytes, the file has %zu", path,
                         f.size < 84 + 50 * n ? "truncated" : "malformed", (unsigned long long)n,
                         (unsigned long long)(84 + 50 * n), f.size);
    }
    mb_unmap_file(&f);
    size_t nc = corners.size;
    mb_mesh m;
    memset(&m, 0, sizeof m);
    uint32_t *canon = NULL;
    if (r == MB_OK && nc >= UINT32_MAX)
        r = mb_error_set(err, MB_ERR_INPUT, "%s: too many triangles for 32-bit indices", path);
    if (r == MB_OK) {
        canon = malloc((nc ? nc : 1) * sizeof *canon);
        r = canon ? mb_weld_positions(corners.data, nc, canon, err)
                  : mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory welding vertices", path);
    }
    if (r == MB_OK) {
        /* compact: canon[c] <= c, so the vertex of a repeated position is already numbered */
        const double *pos = corners.data;
        size_t nv = 0;
        for (size_t c = 0; c < nc; ++c)
            nv += canon[c] == c;
        r = mb_mesh_alloc(&m, nv, nc / 3, 0, 0, 0, err);
        nv = 0;
        for (size_t c = 0; r == MB_OK && c < nc; ++c) {
            if (canon[c] == c) {
                memcpy(m.positions + 3 * nv, pos + 3 * c, 3 * sizeof(double));
                canon[c] = (uint32_t)nv++;
            } else {
                canon[c] = canon[canon[c]];
            }
            m.indices[c] = canon[c];
        }
    }
    free(canon);
    mb_grow_free(&corners);
    return mb_reader_hand_over(r, &m, out);
}
