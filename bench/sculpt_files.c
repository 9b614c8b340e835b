/* sculpt_files.c - the sculpt fixture written as a sculpting tool exports it (contract:
 * sculpt_files.h). */
#define _POSIX_C_SOURCE 200809L
#include "sculpt_files.h"

#include "fixtures.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

mb_result bench_sculpt_with_attributes(size_t triangles, mb_mesh *low, mb_mesh *high, float **vertex_uv,
                                       mb_error *err)
{
    *vertex_uv = NULL;
    mb_result r = mb_fixture_sculpt(triangles, low, high, err);
    if (r != MB_OK)
        return r;
    float *vuv = malloc(2 * high->vertex_count * sizeof(float));
    high->uvs = malloc(6 * high->triangle_count * sizeof(float));
    high->normals = malloc(3 * high->vertex_count * sizeof(float));
    if (!vuv || !high->uvs || !high->normals) {
        free(vuv);
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory for the sculpt's attributes");
    }
    if ((r = mb_mesh_vertex_normals(high, high->normals, err)) != MB_OK) {
        free(vuv);
        return r;
    }
    /* u from longitude, v from latitude */
    for (size_t v = 0; v < high->vertex_count; ++v) {
        const double *p = high->positions + 3 * v;
        double len = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        vuv[2 * v] = (float)(0.5 + atan2(p[2], p[0]) / (2 * M_PI));
        vuv[2 * v + 1] = (float)(0.5 + asin(len > 0 ? p[1] / len : 0) / M_PI);
    }
    for (size_t c = 0; c < 3 * high->triangle_count; ++c) { /* glTF's v-down convention inside */
        high->uvs[2 * c] = vuv[2 * (size_t)high->indices[c]];
        high->uvs[2 * c + 1] = 1.0f - vuv[2 * (size_t)high->indices[c] + 1];
    }
    *vertex_uv = vuv;
    return MB_OK;
}

static int write_mtl(const char *dir)
{
    char path[1100];
    snprintf(path, sizeof path, "%s/sculpt.mtl", dir);
    FILE *f = fopen(path, "wb");
    if (!f)
        return 0;
    fprintf(f, "newmtl clay\nKd 0.8 0.7 0.6\nPm 0\nPr 0.6\n");
    return fclose(f) == 0;
}

int bench_write_sculpt_obj(const char *path, const char *dir, const mb_mesh *m, const float *vertex_uv)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return 0;
    static char buf[1 << 20];
    setvbuf(f, buf, _IOFBF, sizeof buf);
    fprintf(f, "# maskbake benchmark sculpt\nmtllib sculpt.mtl\no sculpt\n");
    for (size_t v = 0; v < m->vertex_count; ++v) {
        const double *p = m->positions + 3 * v;
        fprintf(f, "v %.6f %.6f %.6f\n", p[0], p[1], p[2]);
    }
    for (size_t v = 0; v < m->vertex_count; ++v)
        fprintf(f, "vt %.6f %.6f\n", vertex_uv[2 * v], vertex_uv[2 * v + 1]);
    for (size_t v = 0; v < m->vertex_count; ++v) {
        const float *n = m->normals + 3 * v;
        fprintf(f, "vn %.4f %.4f %.4f\n", n[0], n[1], n[2]);
    }
    fprintf(f, "s 1\nusemtl clay\n");
    for (size_t t = 0; t < m->triangle_count; ++t) {
        const uint32_t *c = m->indices + 3 * t;
        fprintf(f, "f %u/%u/%u %u/%u/%u %u/%u/%u\n", c[0] + 1, c[0] + 1, c[0] + 1, c[1] + 1, c[1] + 1, c[1] + 1,
                c[2] + 1, c[2] + 1, c[2] + 1);
    }
    return (fclose(f) == 0) & write_mtl(dir);
}
