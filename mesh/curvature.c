/* curvature.c - cotangent mean curvature per vertex and its scale (contract: curvature.h). */
#include "mesh/curvature.h"

#include "mesh/weld.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static double dot3(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static void cross3(const double *a, const double *b, double *out)
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

mb_result mb_mesh_mean_curvature(const mb_mesh *mesh, float *h, double *area, mb_error *err)
{
    const size_t nv = mesh->vertex_count;
    float *normals = malloc((nv ? nv : 1) * 3 * sizeof *normals);
    uint32_t *canon = malloc((nv ? nv : 1) * sizeof *canon);
    double *sum = calloc(nv ? 4 * nv : 1, sizeof *sum); /* per canonical vertex: cot sum xyz, area */
    mb_result r = normals && canon && sum ? MB_OK
                  : mb_error_set(err, MB_ERR_NOMEM, "curvature: out of memory for %zu vertices", nv);
    /* Checks the indices and positions too; its normals are welded like the operator. */
    if (r == MB_OK)
        r = mb_mesh_welded_normals(mesh, normals, err);
    if (r == MB_OK)
        r = mb_weld_positions(mesh->positions, mesh->vertex_count, canon, err);
    if (r != MB_OK) {
        free(normals), free(canon), free(sum);
        return r;
    }
    for (size_t t = 0; t < mesh->triangle_count; ++t) {
        uint32_t v[3];
        const double *p[3];
        for (int k = 0; k < 3; ++k) {
            v[k] = canon[mesh->indices[3 * t + (size_t)k]];
            p[k] = mesh->positions + 3 * (size_t)v[k];
        }
        /* e[k] is the edge opposite corner k, from corner k+1 to corner k+2. */
        double e[3][3], c[3];
        for (int k = 0; k < 3; ++k)
            for (int i = 0; i < 3; ++i)
                e[k][i] = p[(k + 2) % 3][i] - p[(k + 1) % 3][i];
        cross3(e[2], e[0], c); /* (p1 - p0) x (p2 - p1): twice the area vector */
        double area2 = sqrt(dot3(c, c));
        if (!(area2 > 0) || !isfinite(area2))
            continue;
        /* cot of the angle at corner k: the edges leaving k are -e[k+2] and e[k+1]. */
        double cot[3];
        for (int k = 0; k < 3; ++k)
            cot[k] = -dot3(e[(k + 2) % 3], e[(k + 1) % 3]) / area2;
        int obtuse = -1;
        for (int k = 0; k < 3; ++k)
            if (cot[k] < 0)
                obtuse = k;
        for (int k = 0; k < 3; ++k) {
            int a = (k + 1) % 3, b = (k + 2) % 3;
            double *s = sum + 4 * (size_t)v[k];
            /* Edge k-a is opposite b, edge k-b opposite a. */
            for (int i = 0; i < 3; ++i)
                s[i] += cot[b] * (p[k][i] - p[a][i]) + cot[a] * (p[k][i] - p[b][i]);
            double mixed;
            if (obtuse < 0) /* the Voronoi region inside the triangle */
                mixed = (dot3(e[b], e[b]) * cot[b] + dot3(e[a], e[a]) * cot[a]) / 8.0;
            else
                mixed = area2 / (obtuse == k ? 4.0 : 8.0);
            s[3] += mixed;
        }
    }
    for (size_t i = 0; i < nv; ++i) {
        const double *s = sum + 4 * (size_t)canon[i];
        double n[3] = {normals[3 * i], normals[3 * i + 1], normals[3 * i + 2]};
        h[i] = s[3] > 0 ? (float)(dot3(s, n) / (4.0 * s[3])) : 0.0f;
        if (area)
            area[i] = canon[i] == i ? s[3] : 0.0;
    }
    free(normals), free(canon), free(sum);
    return MB_OK;
}

typedef struct weighted { float value; double weight; size_t index; } weighted;

static int by_value(const void *a, const void *b)
{
    const weighted *x = a, *y = b;
    if (x->value != y->value)
        return x->value < y->value ? -1 : 1;
    return x->index < y->index ? -1 : x->index > y->index;
}

double mb_curvature_scale(const float *h, const double *area, size_t count)
{
    weighted *w = malloc((count ? count : 1) * sizeof *w);
    if (!w)
        return 0.0;
    double total = 0;
    size_t n = 0;
    for (size_t i = 0; i < count; ++i)
        if (area[i] > 0) {
            w[n].value = fabsf(h[i]);
            w[n].weight = area[i];
            w[n].index = i;
            total += area[i];
            ++n;
        }
    qsort(w, n, sizeof *w, by_value);
    double scale = 0, acc = 0;
    for (size_t i = 0; i < n; ++i) {
        acc += w[i].weight;
        if (acc >= 0.9 * total) {
            scale = w[i].value;
            break;
        }
    }
    free(w);
    return scale;
}
