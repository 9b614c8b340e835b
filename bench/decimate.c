/* decimate.c - makes a low poly (or a variant of a high poly) from a real sample model, for the
 * real-asset measurements (bench/real_assets.sh):
 *
 *   decimate IN OUT [--triangles N] [--uv keep|grid] [--reverse] [--turn-x]
 *
 * --triangles N: meshoptimizer's simplifier down to about N triangles (0 or absent: no
 *   decimation). Vertices are welded by position (and UV under --uv keep, so UV seams stay
 *   seams) first.
 * --uv keep: the file's own UVs (the default when it has any, and without --triangles); --uv
 *   grid: every triangle in its own cell of a square grid, its shape kept (scaled to fit), so
 *   any mesh gets an atlas that covers every triangle once.
 * --reverse: every triangle's winding reversed (an inside-out export).
 * --turn-x: a 90-degree turn about X (y, z) -> (-z, y): a Z-up file as Y-up.
 * OUT's format follows its extension (mb_mesh_save). */
#include "maskbake.h"

#include <math.h>
#include <meshoptimizer.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* One vertex per distinct (position, UV) of the corners. */
typedef struct corner_key {
    double p[3];
    float uv[2];
    uint32_t corner;
} corner_key;

static int key_cmp(const void *a, const void *b)
{
    const corner_key *x = a, *y = b;
    for (int k = 0; k < 3; ++k)
        if (x->p[k] != y->p[k])
            return x->p[k] < y->p[k] ? -1 : 1;
    for (int k = 0; k < 2; ++k)
        if (x->uv[k] != y->uv[k])
            return x->uv[k] < y->uv[k] ? -1 : 1;
    return x->corner < y->corner ? -1 : x->corner > y->corner;
}

/* The decimated mesh: welded by position and (keep_uvs) UV, simplified, UVs per corner kept. */
static int decimate(const mb_mesh *in, size_t target, int keep_uvs, mb_mesh *out)
{
    const size_t nc = 3 * in->triangle_count;
    corner_key *keys = malloc(nc * sizeof *keys);
    uint32_t *index = malloc(nc * sizeof *index), *simplified = malloc(nc * sizeof *simplified);
    float *pos = malloc(3 * nc * sizeof *pos), *uv = malloc(2 * nc * sizeof *uv);
    if (!keys || !index || !simplified || !pos || !uv)
        return 1;
    for (size_t c = 0; c < nc; ++c) {
        memcpy(keys[c].p, in->positions + 3 * in->indices[c], sizeof keys[c].p);
        keys[c].uv[0] = in->uvs && keep_uvs ? in->uvs[2 * c] : 0.0f;
        keys[c].uv[1] = in->uvs && keep_uvs ? in->uvs[2 * c + 1] : 0.0f;
        keys[c].corner = (uint32_t)c;
    }
    qsort(keys, nc, sizeof *keys, key_cmp);
    size_t nv = 0;
    for (size_t c = 0; c < nc; ++c) {
        if (!c || memcmp(keys[c].p, keys[c - 1].p, sizeof keys[c].p) || memcmp(keys[c].uv, keys[c - 1].uv, 8)) {
            for (int k = 0; k < 3; ++k)
                pos[3 * nv + k] = (float)keys[c].p[k];
            memcpy(uv + 2 * nv, keys[c].uv, 8);
            ++nv;
        }
        index[keys[c].corner] = (uint32_t)(nv - 1);
    }
    float err_out = 0;
    size_t n = meshopt_simplify(simplified, index, nc, pos, nv, 3 * sizeof(float), 3 * target, 1.0f, 0, &err_out);
    if (n > 3 * target * 13 / 10) /* stuck above the target: let the simplifier pass over topology */
        n = meshopt_simplifySloppy(simplified, index, nc, pos, nv, 3 * sizeof(float), 3 * target, 1.0f, &err_out);
    /* Only the vertices the simplified triangles use, in the order they first appear. */
    size_t used = 0;
    for (size_t v = 0; v < nv; ++v)
        index[v] = UINT32_MAX;
    for (size_t c = 0; c < n; ++c)
        if (index[simplified[c]] == UINT32_MAX)
            index[simplified[c]] = (uint32_t)used++;
    mb_error e = {{0}};
    if (mb_mesh_alloc(out, used, n / 3, 0, 0, 1, &e) != MB_OK)
        return 1;
    for (size_t v = 0; v < nv; ++v)
        for (int k = 0; k < 3 && index[v] != UINT32_MAX; ++k)
            out->positions[3 * index[v] + k] = pos[3 * v + k];
    for (size_t c = 0; c < n; ++c) {
        out->indices[c] = index[simplified[c]];
        memcpy(out->uvs + 2 * c, uv + 2 * simplified[c], 8);
    }
    free(keys), free(index), free(simplified), free(pos), free(uv);
    fprintf(stderr, "decimate: %zu -> %zu triangles (relative error %.4g)\n", in->triangle_count, n / 3, err_out);
    return 0;
}

/* Each triangle in its own grid cell, laid flat in its plane and scaled to fit the cell. */
static void grid_uvs(mb_mesh *m)
{
    const size_t side = (size_t)ceil(sqrt((double)m->triangle_count));
    const double cell = 1.0 / (double)side, pad = 0.15 * cell;
    for (size_t t = 0; t < m->triangle_count; ++t) {
        const double *a = m->positions + 3 * m->indices[3 * t], *b = m->positions + 3 * m->indices[3 * t + 1],
                     *c = m->positions + 3 * m->indices[3 * t + 2];
        double e1[3], e2[3], l1 = 0, d = 0;
        for (int k = 0; k < 3; ++k)
            e1[k] = b[k] - a[k], e2[k] = c[k] - a[k];
        for (int k = 0; k < 3; ++k)
            l1 += e1[k] * e1[k], d += e1[k] * e2[k];
        l1 = sqrt(l1);
        double x2 = l1 > 0 ? d / l1 : 0, l2 = 0;
        for (int k = 0; k < 3; ++k)
            l2 += e2[k] * e2[k];
        double y2 = sqrt(fmax(0.0, l2 - x2 * x2));
        /* corners (0,0) (l1,0) (x2,y2): fit the box [min x, max x] x [0, y2] into the cell */
        double x0 = fmin(0.0, x2), x1 = fmax(l1, x2), w = x1 - x0, h = y2, s = fmax(w, h);
        s = s > 0 ? (cell - 2 * pad) / s : 0;
        const double u0 = (double)(t % side) * cell + pad, v0 = (double)(t / side) * cell + pad;
        const double xs[3] = {0, l1, x2}, ys[3] = {0, 0, y2};
        for (int k = 0; k < 3; ++k) {
            m->uvs[6 * t + 2 * k] = (float)(u0 + (xs[k] - x0) * s);
            m->uvs[6 * t + 2 * k + 1] = (float)(v0 + ys[k] * s);
        }
    }
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: decimate IN OUT [--triangles N] [--uv keep|grid] [--reverse] [--turn-x]\n");
        return 2;
    }
    size_t target = 0;
    int grid = -1, reverse = 0, turn = 0;
    for (int i = 3; i < argc; ++i) {
        if (!strcmp(argv[i], "--triangles") && i + 1 < argc)
            target = strtoul(argv[++i], NULL, 10);
        else if (!strcmp(argv[i], "--uv") && i + 1 < argc)
            grid = !strcmp(argv[++i], "grid");
        else if (!strcmp(argv[i], "--reverse"))
            reverse = 1;
        else if (!strcmp(argv[i], "--turn-x"))
            turn = 1;
        else {
            fprintf(stderr, "decimate: unknown argument %s\n", argv[i]);
            return 2;
        }
    }
    mb_mesh in, out = {0};
    mb_error err = {{0}};
    if (mb_mesh_load(argv[1], NULL, &in, &err) != MB_OK) {
        fprintf(stderr, "decimate: %s\n", err.message);
        return 1;
    }
    if (grid < 0) /* a low poly needs an atlas; a variant of a high poly keeps what it has */
        grid = target && !in.uvs;
    if (target ? decimate(&in, target, !grid, &out) : mb_mesh_copy(&in, &out, &err) != MB_OK) {
        fprintf(stderr, "decimate: failed: %s\n", err.message);
        return 1;
    }
    if (grid) {
        if (!out.uvs && !(out.uvs = calloc(6 * out.triangle_count, sizeof *out.uvs)))
            return 1;
        grid_uvs(&out);
    }
    if (reverse)
        for (size_t t = 0; t < out.triangle_count; ++t) {
            uint32_t *f = out.indices + 3 * t;
            uint32_t s = f[1];
            f[1] = f[2], f[2] = s;
            if (out.uvs)
                for (int k = 0; k < 2; ++k) {
                    float u = out.uvs[6 * t + 2 + k];
                    out.uvs[6 * t + 2 + k] = out.uvs[6 * t + 4 + k];
                    out.uvs[6 * t + 4 + k] = u;
                }
        }
    if (reverse && out.normals) /* a reversed export's normals point in too */
        for (size_t i = 0; i < 3 * out.vertex_count; ++i)
            out.normals[i] = -out.normals[i];
    if (turn) {
        const double r[9] = {1, 0, 0, 0, 0, -1, 0, 1, 0};
        mb_mesh_transform(&out, 1.0, r, NULL);
    }
    free(out.face_normals);
    out.face_normals = NULL;
    if (mb_mesh_save(argv[2], &out, &err) != MB_OK) {
        fprintf(stderr, "decimate: %s\n", err.message);
        return 1;
    }
    mb_mesh_free(&in);
    mb_mesh_free(&out);
    return 0;
}
