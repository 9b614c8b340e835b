/* pass_id.c - the ID map: a colour per region of the high poly (mb_id_source: its materials, its
 * connected parts, or its vertex-colour regions), for masks in texture painting tools. Regions
 * are numbered in prepare from the mesh alone (so the same mesh gives the same numbers and
 * colours in every bake, at any thread count); a texel takes the region most of its hits lie in
 * (a tie: the lowest number), never a blend, and that region's colour (mb_id_color). No rays. */
#include "bake/pass.h"

#include "mesh/weld.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

const char *mb_id_source_name(mb_id_source source)
{
    static const char *const names[MB_ID_COUNT] = {"default", "material", "part", "vertex-color"};
    return (unsigned)source < MB_ID_COUNT ? names[source] : NULL;
}

/* HSV with h, s, v in [0, 1] to RGB. */
static void hsv_to_rgb(double h, double s, double v, float rgb[3])
{
    const double h6 = h * 6.0;
    const int sector = (int)floor(h6) % 6;
    const double f = h6 - floor(h6), p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
    const double table[6][3] = {{v, t, p}, {q, v, p}, {p, v, t}, {p, q, v}, {t, p, v}, {v, p, q}};
    for (int c = 0; c < 3; ++c)
        rgb[c] = (float)table[sector][c];
}

void mb_id_color(uint32_t index, float rgb[3])
{
    /* Hue steps by the golden ratio's fraction (successive hues far apart, never repeating);
     * saturation and value cycle through 5 and 7 levels (coprime: 35 combinations), so hues
     * that come close again differ in the other two. The first 8-bit collision is at 5393. */
    static const double saturation[5] = {0.9, 0.6, 0.75, 0.45, 0.82};
    static const double value[7] = {0.95, 0.7, 0.85, 0.6, 0.9, 0.78, 0.65};
    const double hue = fmod(0.13 + (double)index * 0.6180339887498949, 1.0);
    hsv_to_rgb(hue, saturation[index % 5], value[index % 7], rgb);
}

typedef struct id_data {
    uint32_t *region;           /* the high poly's triangles' region numbers */
    uint32_t count;             /* regions */
    mb_id_source source;        /* resolved */
} id_data;

typedef struct id_state {
    uint32_t count;
    uint32_t region[MB_MAX_SUPERSAMPLE * MB_MAX_SUPERSAMPLE];
} id_state;

static void id_release(void *data)
{
    id_data *d = data;
    if (d)
        free(d->region);
    free(d);
}

static uint32_t find_root(uint32_t *parent, uint32_t v)
{
    while (parent[v] != v)
        v = parent[v] = parent[parent[v]];
    return v;
}

/* Connected parts: triangles sharing a vertex (welded by position) are one part; numbered in
 * order of each part's first triangle. */
static mb_result number_parts(const mb_mesh *m, id_data *d, mb_error *err)
{
    uint32_t *canon = malloc(m->vertex_count * sizeof *canon);
    uint32_t *parent = malloc(m->vertex_count * sizeof *parent);
    uint32_t *number = malloc(m->vertex_count * sizeof *number);
    mb_result r = canon && parent && number ? mb_weld_positions(m->positions, m->vertex_count, canon, err)
                                            : mb_error_set(err, MB_ERR_NOMEM, "id: out of memory for the parts");
    if (r == MB_OK) {
        for (size_t v = 0; v < m->vertex_count; ++v)
            parent[v] = (uint32_t)v, number[v] = UINT32_MAX;
        for (size_t t = 0; t < m->triangle_count; ++t) {
            const uint32_t *c = m->indices + 3 * t;
            uint32_t a = find_root(parent, canon[c[0]]);
            for (int k = 1; k < 3; ++k) {
                uint32_t b = find_root(parent, canon[c[k]]);
                if (a != b)
                    parent[a < b ? b : a] = a < b ? a : b, a = a < b ? a : b;
            }
        }
        for (size_t t = 0; t < m->triangle_count; ++t) {
            uint32_t root = find_root(parent, canon[m->indices[3 * t]]);
            if (number[root] == UINT32_MAX)
                number[root] = d->count++;
            d->region[t] = number[root];
        }
    }
    free(canon);
    free(parent);
    free(number);
    return r;
}

/* Vertex-colour regions: a triangle's first corner's colour to 8 bits a channel; each distinct
 * colour a region, numbered in order of first use. Sorted (colour, triangle) pairs: O(n log n). */
static int compare_u64(const void *a, const void *b)
{
    const uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return (x > y) - (x < y);
}

static mb_result number_colors(const mb_mesh *m, id_data *d, mb_error *err)
{
    const size_t n = m->triangle_count;
    uint64_t *pairs = malloc(n * sizeof *pairs), *firsts = malloc(n * sizeof *firsts);
    if (!pairs || !firsts) {
        free(pairs);
        free(firsts);
        return mb_error_set(err, MB_ERR_NOMEM, "id: out of memory for the colour regions");
    }
    for (size_t t = 0; t < n; ++t) {
        const float *c = m->colors + 4 * (size_t)m->indices[3 * t];
        uint64_t key = 0;
        for (int k = 0; k < 3; ++k) {
            const float v = c[k] < 0 ? 0 : c[k] > 1 ? 1 : c[k];
            key = key << 8 | (uint64_t)lrintf(v * 255.0f);
        }
        pairs[t] = key << 32 | (uint64_t)t; /* triangle counts are below 2^32 */
    }
    qsort(pairs, n, sizeof *pairs, compare_u64);
    /* Each colour's first triangle (the lowest of its run), with the run's start. */
    size_t colours = 0;
    for (size_t i = 0; i < n; ++i)
        if (i == 0 || pairs[i] >> 32 != pairs[i - 1] >> 32)
            firsts[colours++] = (pairs[i] & 0xffffffffu) << 32 | (uint64_t)i;
    qsort(firsts, colours, sizeof *firsts, compare_u64); /* in order of first use */
    for (size_t r = 0; r < colours; ++r)
        for (size_t i = (size_t)(firsts[r] & 0xffffffffu); i < n && (i == (size_t)(firsts[r] & 0xffffffffu) ||
                                                                   pairs[i] >> 32 == pairs[i - 1] >> 32); ++i)
            d->region[pairs[i] & 0xffffffffu] = (uint32_t)r;
    d->count = (uint32_t)colours;
    free(pairs);
    free(firsts);
    return MB_OK;
}

static mb_result id_prepare(const mb_bake_setup *setup, void **data, mb_error *err)
{
    const mb_mesh *m = setup->high;
    id_data *d = calloc(1, sizeof *d);
    if (d)
        d->region = malloc(m->triangle_count * sizeof *d->region);
    if (!d || !d->region) {
        id_release(d);
        return mb_error_set(err, MB_ERR_NOMEM, "id: out of memory for %zu triangles", m->triangle_count);
    }
    const int has_materials = m->materials && m->triangle_materials && m->material_count;
    d->source = setup->opts->id_source;
    if (d->source == MB_ID_DEFAULT)
        d->source = has_materials ? MB_ID_MATERIAL : MB_ID_PART;
    mb_result r = MB_OK;
    if ((unsigned)d->source >= MB_ID_COUNT)
        r = mb_error_set(err, MB_ERR_USAGE, "id: unknown region source %d", (int)d->source);
    else if (d->source == MB_ID_MATERIAL && (r = mb_pass_check_materials(m, "high poly", "id", err)) == MB_OK) {
        d->count = (uint32_t)m->material_count;
        memcpy(d->region, m->triangle_materials, m->triangle_count * sizeof *d->region);
    } else if (d->source == MB_ID_PART)
        r = number_parts(m, d, err);
    else if (d->source == MB_ID_VERTEX_COLOR)
        r = m->colors ? number_colors(m, d, err)
                      : mb_error_set(err, MB_ERR_INPUT, "high poly: no vertex colours, which id by vertex-color needs");
    if (r != MB_OK) {
        id_release(d);
        return r;
    }
    *data = d;
    return MB_OK;
}

static void id_begin(mb_pass_run *run, const mb_pass_texel *texel)
{
    (void)texel;
    ((id_state *)run->state)->count = 0;
}

static void id_accumulate(mb_pass_run *run, const mb_pass_texel *texel, const mb_pass_sample *sample)
{
    (void)texel;
    const id_data *d = run->data;
    id_state *s = run->state;
    s->region[s->count++] = d->region[sample->hit->triangle];
}

static int id_end(mb_pass_run *run, const mb_pass_texel *texel)
{
    const id_state *s = run->state;
    static const mb_signal sig[3] = {MB_SIG_ID_R, MB_SIG_ID_G, MB_SIG_ID_B};
    float rgb[3] = {0, 0, 0};
    if (s->count) {
        uint32_t best = s->region[0], best_votes = 0;
        for (uint32_t i = 0; i < s->count; ++i) {
            uint32_t votes = 0;
            for (uint32_t j = 0; j < s->count; ++j)
                votes += s->region[j] == s->region[i];
            if (votes > best_votes || (votes == best_votes && s->region[i] < best))
                best = s->region[i], best_votes = votes;
        }
        mb_id_color(best, rgb);
    }
    for (int c = 0; c < 3; ++c)
        mb_pass_put(run->setup, sig[c], texel->index, rgb[c]);
    return s->count > 0;
}

static mb_result id_finish(const mb_bake_setup *setup, void *data, const uint8_t *coverage, const uint8_t *miss,
                           mb_bake_stats *stats, mb_error *err)
{
    (void)setup, (void)coverage, (void)miss, (void)err;
    const id_data *d = data;
    stats->id_source = d->source;
    stats->id_count = d->count;
    return MB_OK;
}

const mb_pass mb_pass_id = {
    .name = "id",
    .reads = MB_INPUT_HIGH | MB_INPUT_PROJECTION,
    .writes = MB_SIGNAL_BIT(MB_SIG_ID_R) | MB_SIGNAL_BIT(MB_SIG_ID_G) | MB_SIGNAL_BIT(MB_SIG_ID_B),
    .state_size = sizeof(id_state),
    .prepare = id_prepare,
    .release = id_release,
    .begin = id_begin,
    .accumulate = id_accumulate,
    .end = id_end,
    .finish = id_finish,
};
