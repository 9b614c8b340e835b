/* project.c - finding the high-poly surface under each low-poly texel sample. */
#include "bake/project.h"

#include <math.h>

static inline double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

void mb_surface_hit_from_triangle(const mb_scene *scene, uint32_t triangle, float u, float v,
                                  mb_surface_hit *hit)
{
    const uint32_t *t = scene->mesh->indices + 3 * (size_t)triangle;
    double p0[3], p1[3], p2[3];
    mb_scene_vertex(scene, t[0], p0);
    mb_scene_vertex(scene, t[1], p1);
    mb_scene_vertex(scene, t[2], p2);
    double w = 1.0 - (double)u - (double)v;
    double e1[3], e2[3], ng[3], ns[3] = {0, 0, 0};
    for (int c = 0; c < 3; ++c) {
        hit->position[c] = (float)(w * p0[c] + (double)u * p1[c] + (double)v * p2[c]);
        e1[c] = p1[c] - p0[c];
        e2[c] = p2[c] - p0[c];
    }
    ng[0] = e1[1] * e2[2] - e1[2] * e2[1];
    ng[1] = e1[2] * e2[0] - e1[0] * e2[2];
    ng[2] = e1[0] * e2[1] - e1[1] * e2[0];
    const float *n0 = scene->shading_normals + 3 * (size_t)t[0];
    const float *n1 = scene->shading_normals + 3 * (size_t)t[1];
    const float *n2 = scene->shading_normals + 3 * (size_t)t[2];
    for (int c = 0; c < 3; ++c)
        ns[c] = w * n0[c] + (double)u * n1[c] + (double)v * n2[c];
    double lg = sqrt(dot3(ng, ng)), ls = sqrt(dot3(ns, ns));
    /* Embree does not report hits on zero-area triangles, but guard both normals anyway. */
    if (!(lg > 0)) {
        ng[0] = 0, ng[1] = 1, ng[2] = 0, lg = 1;
    }
    if (!(ls > 1e-12)) {
        for (int c = 0; c < 3; ++c)
            ns[c] = ng[c];
        ls = lg;
    }
    double flip = dot3(ng, ns) < 0 ? -1.0 : 1.0;
    hit->triangle = triangle;
    hit->u = u;
    hit->v = v;
    for (int c = 0; c < 3; ++c) {
        hit->shading_normal[c] = (float)(ns[c] / ls);
        hit->geometric_normal[c] = (float)(flip * ng[c] / lg);
    }
}

/* Nearest high-poly hit along org + t dir, t in [0, tfar]; returns t or INFINITY. */
static float intersect(const mb_scene *s, const float org[3], const float dir[3], float tfar,
                       uint32_t *prim, float *u, float *v)
{
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    struct RTCRayHit rh; /* RTC_ALIGN(16) by declaration */
    rh.ray.org_x = org[0], rh.ray.org_y = org[1], rh.ray.org_z = org[2];
    rh.ray.dir_x = dir[0], rh.ray.dir_y = dir[1], rh.ray.dir_z = dir[2];
    rh.ray.tnear = 0.0f;
    rh.ray.tfar = tfar;
    rh.ray.time = 0.0f;
    rh.ray.mask = MB_SCENE_MASK_HIGH; /* the floor is an AO occluder, not a surface to bake */
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(s->scene, &ctx, &rh);
    if (rh.hit.geomID != s->high_geometry)
        return INFINITY;
    *prim = rh.hit.primID;
    *u = rh.hit.u;
    *v = rh.hit.v;
    return rh.ray.tfar;
}

/* Interpolates a corner attribute (double positions) of triangle tri with barycentrics b. */
static void interpolate_position(const mb_mesh *m, uint32_t tri, const float b[3], double out[3])
{
    const uint32_t *t = m->indices + 3 * (size_t)tri;
    for (int c = 0; c < 3; ++c)
        out[c] = (double)b[0] * m->positions[3 * (size_t)t[0] + c] +
                 (double)b[1] * m->positions[3 * (size_t)t[1] + c] +
                 (double)b[2] * m->positions[3 * (size_t)t[2] + c];
}

int mb_project_sample(const mb_projector *p, const mb_texel_sample *sample, mb_surface_hit *hit,
                      uint64_t *rays)
{
    const mb_scene *s = p->scene;
    const uint32_t *t = p->low->indices + 3 * (size_t)sample->triangle;
    const float *b = sample->bary;
    double pw[3], n[3];
    interpolate_position(p->low, sample->triangle, b, pw);
    for (int c = 0; c < 3; ++c)
        n[c] = (double)b[0] * p->low_normals[3 * (size_t)t[0] + c] +
               (double)b[1] * p->low_normals[3 * (size_t)t[1] + c] +
               (double)b[2] * p->low_normals[3 * (size_t)t[2] + c];
    double ln = sqrt(dot3(n, n));
    if (!(ln > 1e-12)) {
        /* Opposite welded normals can cancel inside a triangle: use its own normal there. */
        double q0[3], q1[3], q2[3];
        for (int c = 0; c < 3; ++c) {
            q0[c] = p->low->positions[3 * (size_t)t[0] + c];
            q1[c] = p->low->positions[3 * (size_t)t[1] + c] - q0[c];
            q2[c] = p->low->positions[3 * (size_t)t[2] + c] - q0[c];
        }
        n[0] = q1[1] * q2[2] - q1[2] * q2[1];
        n[1] = q1[2] * q2[0] - q1[0] * q2[2];
        n[2] = q1[0] * q2[1] - q1[1] * q2[0];
        ln = sqrt(dot3(n, n));
        if (!(ln > 0)) {
            n[0] = 0, n[1] = 1, n[2] = 0, ln = 1;
        }
    }
    float org[3], dir[3];
    for (int c = 0; c < 3; ++c) {
        org[c] = (float)(pw[c] - s->centre[c]); /* re-centred in double, rounded once */
        dir[c] = (float)(n[c] / ln);
    }

    uint32_t prim = 0;
    float u = 0, v = 0;
    if (p->cage) {
        double cw[3], d[3];
        interpolate_position(p->cage, sample->triangle, b, cw);
        for (int c = 0; c < 3; ++c)
            d[c] = pw[c] - cw[c];
        double len = sqrt(dot3(d, d));
        float corg[3], cdir[3], tfar;
        if (len > 1e-9 * (s->diagonal > 0 ? s->diagonal : 1.0)) {
            for (int c = 0; c < 3; ++c) {
                corg[c] = (float)(cw[c] - s->centre[c]);
                cdir[c] = (float)(d[c] / len);
            }
            tfar = (float)(len + (double)p->ray_back);
        } else {
            /* The cage touches the low poly here: search inward along the normal. */
            for (int c = 0; c < 3; ++c) {
                corg[c] = org[c];
                cdir[c] = -dir[c];
            }
            tfar = p->ray_back;
        }
        *rays += 1;
        if (isinf(intersect(s, corg, cdir, tfar, &prim, &u, &v)))
            return 0;
    } else {
        float back[3] = {-dir[0], -dir[1], -dir[2]};
        uint32_t prim_b = 0;
        float ub = 0, vb = 0;
        float tf = p->ray_front > 0 ? intersect(s, org, dir, p->ray_front, &prim, &u, &v) : INFINITY;
        /* Only a nearer back hit can win: the front hit's distance bounds the back ray, which
         * makes it nearly free where the high poly lies on or just outside the low poly. */
        float back_far = tf < p->ray_back ? tf : p->ray_back;
        float tb = p->ray_back > 0 ? intersect(s, org, back, back_far, &prim_b, &ub, &vb) : INFINITY;
        *rays += (p->ray_front > 0) + (p->ray_back > 0);
        if (isinf(tf) && isinf(tb))
            return 0;
        if (tb < tf) {
            prim = prim_b;
            u = ub;
            v = vb;
        }
    }
    mb_surface_hit_from_triangle(s, prim, u, v, hit);
    return 1;
}
