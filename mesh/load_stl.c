/* load_stl.c - STL (binary and ASCII) into mb_mesh, corners welded by exact position.
 *
 * A file of exactly 84 + 50 n bytes, n being the count at byte 80, is binary (even when it
 * starts with "solid", as some exporters write); any other file starting with "solid" is ASCII;
 * anything else is a truncated or malformed binary file. STL stores three positions per
 * triangle and no shared vertices, so corners at bit-identical positions become one vertex, in
 * order of first appearance (mb_weld_positions). Facet normals are not read: they describe
 * faces, and mb_mesh holds vertex normals; the winding says which side is out. When most facets
 * that carry a normal (not zero) have it pointing against their winding, a warning names the
 * first: the file's normals and its winding disagree, and the winding is what is read. */
#define _POSIX_C_SOURCE 200809L
#include "mesh/mesh_format.h"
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

/* How the facet normals stand against the winding: facets with a normal that is not zero, those
 * whose normal points against (the cross product of) their corners' order, the first of those. */
typedef struct stl_votes {
    uint64_t given, against, first_against;
} stl_votes;

/* Counts facet number `facet` (corners c[0..9), normal n) into v; zero normals and zero-area
 * facets say nothing. */
static void stl_vote(stl_votes *v, const double *c, const double n[3], uint64_t facet)
{
    const double e1[3] = {c[3] - c[0], c[4] - c[1], c[5] - c[2]}, e2[3] = {c[6] - c[0], c[7] - c[1], c[8] - c[2]};
    const double w[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    const double d = w[0] * n[0] + w[1] * n[1] + w[2] * n[2];
    if (!(n[0] != 0 || n[1] != 0 || n[2] != 0) || !isfinite(d) || d == 0)
        return;
    ++v->given;
    if (d < 0 && !v->against++)
        v->first_against = facet;
}

/* Reads three finite numbers at *pp (before eol), each ended by a blank or eol; 1 and *pp past
 * them, or 0. */
static int read_three(const char **pp, const char *eol, locale_t loc, double x[3])
{
    const char *p = *pp;
    for (int n = 0; n < 3; ++n) {
        while (p < eol && mb_is_blank(*p))
            ++p;
        const char *q = mb_parse_double(p, eol, loc, &x[n]);
        if (!q || (q < eol && !mb_is_blank(*q)) || !isfinite(x[n]))
            return 0;
        p = q;
    }
    *pp = p;
    return 1;
}

/* ASCII STL: "vertex x y z" lines, three per facet, "facet normal nx ny nz" opening each (its
 * normal counted into votes); other keywords only delimit. */
static mb_result read_ascii(const mb_mapped_file *f, const char *path, mb_grow *corners, stl_votes *votes,
                            mb_error *err)
{
    double normal[3] = {0, 0, 0};
    uint64_t facet = 0;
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
            normal[0] = normal[1] = normal[2] = 0; /* a malformed or missing normal says nothing */
            while (p < eol && mb_is_blank(*p))
                ++p;
            double x[3];
            if (eol - p >= 6 && !memcmp(p, "normal", 6) && (p += 6, read_three(&p, eol, loc, x)))
                memcpy(normal, x, sizeof x);
        } else if (wl == 8 && !memcmp(w, "endfacet", 8)) {
            if (facet_vertices != 3)
                r = mb_read_error_at(err, path, line, "facet has %d vertices (3 needed)", facet_vertices);
            else
                stl_vote(votes, (const double *)corners->data + 3 * (corners->size - 3), normal, facet);
            ++facet;
            in_facet = 0;
        } else if (wl == 6 && !memcmp(w, "vertex", 6)) {
            double x[3];
            const int n = read_three(&p, eol, loc, x) ? 3 : 0;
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

mb_result mb_stl_load(const char *path, const mb_load_options *opts, mb_mesh *out, mb_error *err)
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
    stl_votes votes = {0, 0, 0};
    if (f.size >= 84 && f.size == 84 + 50 * n) {
        double *d = n ? mb_grow_push(&corners, 3 * sizeof(double), (size_t)(3 * n)) : NULL;
        if (!d && n)
            r = mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for %llu triangles", path, (unsigned long long)n);
        for (uint64_t t = 0; r == MB_OK && t < n; ++t) {
            for (int k = 0; k < 9; ++k) /* after the 12-byte facet normal */
                d[9 * t + k] = le_float(b + 84 + 50 * t + 12 + 4 * k);
            const double normal[3] = {le_float(b + 84 + 50 * t), le_float(b + 88 + 50 * t), le_float(b + 92 + 50 * t)};
            stl_vote(&votes, d + 9 * t, normal, t);
        }
    } else if (solid) {
        r = read_ascii(&f, path, &corners, &votes, err);
    } else if (f.size < 84) {
        r = mb_error_set(err, MB_ERR_INPUT, "%s: truncated binary STL (shorter than its 84-byte header)", path);
    } else {
        r = mb_error_set(err, MB_ERR_INPUT, "%s: %s binary STL: %llu triangles need %llu bytes, the file has %zu", path,
                         f.size < 84 + 50 * n ? "truncated" : "malformed", (unsigned long long)n,
                         (unsigned long long)(84 + 50 * n), f.size);
    }
    mb_unmap_file(&f);
    if (r == MB_OK && 2 * votes.against > votes.given)
        mb_load_warn(opts, "%s: facet %llu: its normal points against the order of its vertices, as on %llu of the %llu "
                     "facets with a normal: the file is inside out by one of the two, and the vertex order is what "
                     "is read (the facet normals are not)", path, (unsigned long long)votes.first_against,
                     (unsigned long long)votes.against, (unsigned long long)votes.given);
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
