/* udim.c - UDIM tiles of a low poly's UVs (maskbake.h). */
#include "maskbake.h"

#include <ctype.h>
#include <stdio.h>
#include <string.h>

int mb_udim_of_triangle(const mb_mesh *m, size_t t)
{
    double tile[2];
    mb_raster_uv_tile(m->uvs + 6 * t, tile);
    const double row = -tile[1]; /* maskbake's v runs down: v' = 1 - v */
    if (!(tile[0] >= 0 && tile[0] < 10 && row >= 0 && row < 10))
        return 0; /* NaN fails every comparison */
    return MB_UDIM_FIRST + (int)tile[0] + 10 * (int)row;
}

mb_result mb_udim_tiles_used(const mb_mesh *m, const char *path, int by_material, unsigned char *used,
                             mb_error *err)
{
    if (!m->uvs)
        return mb_error_set(err, MB_ERR_INPUT, "%s: has no UVs to find UDIM tiles in", path);
    for (size_t t = 0; t < m->triangle_count; ++t) {
        const int udim = mb_udim_of_triangle(m, t);
        if (!udim) {
            const float *uv = m->uvs + 6 * t;
            float lo[2], hi[2];
            mb_mesh_uv_bounds(m, lo, hi);
            /* Said as UDIM counts them, v upwards (v = 1 - maskbake's v). */
            return mb_error_set(err, MB_ERR_INPUT,
                                "%s: --udim: triangle %zu's UV centroid (u %g, v %g) lies in no UDIM tile 1001..1100 "
                                "(0 <= u < 10 and 0 <= v < 10); the UVs span u %g..%g, v %g..%g", path, t,
                                ((double)uv[0] + uv[2] + uv[4]) / 3, 1 - ((double)uv[1] + uv[3] + uv[5]) / 3,
                                lo[0], hi[0], 1 - (double)hi[1], 1 - (double)lo[1]);
        }
        const size_t group = by_material && m->triangle_materials ? m->triangle_materials[t] : 0;
        used[group * MB_UDIM_COUNT + (size_t)(udim - MB_UDIM_FIRST)] = 1;
    }
    return MB_OK;
}

int mb_udim_name(const char *pattern, int udim, char *out, size_t size, char *why, size_t n)
{
    static const char *const tokens[3] = {"<UDIM>", "<U>", "<V>"};
    const int values[3] = {udim, (udim - MB_UDIM_FIRST) % 10 + 1, (udim - MB_UDIM_FIRST) / 10 + 1};
    int seen[3] = {0, 0, 0};
    size_t len = 0;
    if (!pattern || !*pattern)
        pattern = MB_UDIM_NAME_DEFAULT;
    for (const char *p = pattern; *p;) {
        int k = 0;
        while (k < 3 && strncmp(p, tokens[k], strlen(tokens[k])))
            ++k;
        if (k == 3 && *p == '<')
            return snprintf(why, n, "'%s': unknown token at '%s' (the tokens are <UDIM>, <U> and <V>)", pattern, p), 0;
        /* The names are the glTF's URIs too: the bytes of safe_stem's file stems only. */
        if (k == 3 && !isalnum((unsigned char)*p) && !strchr("-_.", *p))
            return snprintf(why, n, "'%s': '%c' is not a letter, digit, '-', '_' or '.'", pattern, *p), 0;
        const int wrote = k < 3 ? snprintf(out + len, size > len ? size - len : 0, "%d", values[k])
                                : snprintf(out + len, size > len ? size - len : 0, "%c", *p);
        if (wrote < 0 || len + (size_t)wrote >= size || len + (size_t)wrote >= MB_UDIM_NAME_MAX)
            return snprintf(why, n, "'%s' is longer than %d bytes", pattern, MB_UDIM_NAME_MAX - 1), 0;
        len += (size_t)wrote;
        p += k < 3 ? strlen(tokens[k]) : 1;
        if (k < 3)
            seen[k] = 1;
    }
    if (!seen[0] && !(seen[1] && seen[2]))
        return snprintf(why, n, "'%s' names no tile: give <UDIM>, or <U> and <V>", pattern), 0;
    return 1;
}
