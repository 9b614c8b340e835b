/* project.c - finding the high-poly surface under each low-poly texel sample. */
#include "bake/project.h"

#include "mesh/weld.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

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
    double e1[3], e2[3], ng[3], ns[3] = {0, 0, 0}, extent = 0;
    for (int c = 0; c < 3; ++c) {
        hit->position[c] = (float)(w * p0[c] + (double)u * p1[c] + (double)v * p2[c]);
        e1[c] = p1[c] - p0[c];
        e2[c] = p2[c] - p0[c];
        extent = fmax(extent, fmax(fabs(p0[c]), fmax(fabs(p1[c]), fabs(p2[c]))));
    }
    ng[0] = e1[1] * e2[2] - e1[2] * e2[1];
    ng[1] = e1[2] * e2[0] - e1[0] * e2[2];
    ng[2] = e1[0] * e2[1] - e1[1] * e2[0];
    if (scene->shading_normals) {
        const float *n0 = scene->shading_normals + 3 * (size_t)t[0];
        const float *n1 = scene->shading_normals + 3 * (size_t)t[1];
        const float *n2 = scene->shading_normals + 3 * (size_t)t[2];
        for (int c = 0; c < 3; ++c)
            ns[c] = w * n0[c] + (double)u * n1[c] + (double)v * n2[c];
    } else {
        const float *nf = scene->face_normals + 3 * (size_t)triangle; /* a flat-shaded high poly */
        for (int c = 0; c < 3; ++c)
            ns[c] = nf[c];
    }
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
    hit->extent = (float)extent;
    hit->backfacing = 0;
    hit->outside_in_differs = 0;
    for (int c = 0; c < 3; ++c) {
        hit->shading_normal[c] = (float)(ns[c] / ls);
        hit->geometric_normal[c] = (float)(flip * ng[c] / lg);
    }
}

/* Does the hit's surface normal point away from `toward` (the side the projection comes from)? */
static int faces_away(const mb_surface_hit *hit, const float toward[3])
{
    const float *n = hit->geometric_normal;
    return n[0] * toward[0] + n[1] * toward[1] + n[2] * toward[2] < 0.0f;
}

/* One sample's projection in flight: where its ray starts and goes, and what it met. */
typedef struct projection_slot {
    float org[3], dir[3];   /* no cage: P + outer N and -N; with a cage: C and the direction C -> P */
    float outer;            /* no cage: how far outside P the ray starts (<= ray_front) */
    float tfar;             /* the ray's reach */
    float toward[3];        /* the side the projection comes from (back-face test) */
    float t_outer;          /* no cage: ray distance of the outer side's hit nearest P, -1 for none */
    float t_first;          /* windowed: ray distance of the outer side's first hit (the one
                               CAGE_FIRST takes), INFINITY for none */
    uint32_t prim, prim_b;  /* the outer (or cage) and inner sides' hits */
    float u, v, ub, vb;
    int skipped;            /* IGNORE: a back-facing hit was passed over */
} projection_slot;

/* A projection query: Embree hands this pointer to the context filter, which reads the rest. */
typedef struct projection_query {
    struct RTCIntersectContext ctx; /* first member, so the filter can cast back */
    const mb_scene *scene;
    projection_slot *slots;         /* a ray's id is its sample's slot */
    int ignore_back_faces;          /* MB_BACKFACE_IGNORE */
    const uint32_t *high_groups;    /* bake groups: the triangles' groups, or NULL */
    uint32_t group;                 /* the one group met */
    int windowed;                   /* no cage: each ray spans both sides of its sample point */
    int streamed;                   /* rtcIntersect1M streams, not rtcIntersect1 for each ray */
} projection_query;

/* RTCRayN is structure-of-arrays (org x y z, tnear, dir x y z, time, tfar, mask, id, flags),
 * each field N wide; rtcore_ray.h's RTCRayN accessors exist for C++ only. */
enum { MB_RAYN_TFAR = 8, MB_RAYN_ID = 10 };

/* The context filter. Embree calls it for every candidate hit with the ray's tfar set to the
 * candidate's distance, and rejecting one makes it continue the traversal without shrinking tfar.
 * - Bake groups: candidates of another group are rejected first, as if they were not there.
 * - IGNORE: back-facing candidates are rejected, so the nearest front-facing hit is what counts.
 * - Windowed rays: candidates outside the sample point (t <= outer) are rejected and the farthest
 *   of them (the nearest to P) is kept in the slot; candidates inside are accepted, so Embree's
 *   own answer is the inner side's nearest. One ray thus finds the nearest hit on each side of P,
 *   what a front ray and a back ray from P would find, while the BVH around P, where a projection
 *   ray spends its time, is traversed once. Every candidate outside P is seen (none is beyond an
 *   accepted one), so the first of them, the hit CAGE_FIRST would take, is kept too. */
static void projection_filter(const struct RTCFilterFunctionNArguments *args)
{
    projection_query *q = (projection_query *)args->context;
    /* RTCHitN is structure-of-arrays too: Ng x, y, z, u, v, primID, ... each N wide. */
    const float *f = (const float *)args->hit;
    const unsigned *w = (const unsigned *)args->hit;
    const float *rf = (const float *)args->ray;
    const unsigned *ray = (const unsigned *)args->ray;
    const unsigned N = args->N;
    for (unsigned i = 0; i < N; ++i) {
        if (!args->valid[i])
            continue;
        projection_slot *slot = &q->slots[ray[MB_RAYN_ID * N + i]];
        float u = f[3 * N + i], v = f[4 * N + i];
        const uint32_t prim = mb_scene_triangle_of(q->scene, w[5 * N + i], &u, &v);
        if (q->high_groups && q->high_groups[prim] != q->group) {
            args->valid[i] = 0;
            continue;
        }
        if (q->ignore_back_faces) {
            mb_surface_hit h;
            mb_surface_hit_from_triangle(q->scene, prim, u, v, &h);
            if (faces_away(&h, slot->toward)) {
                args->valid[i] = 0;
                slot->skipped = 1;
                continue;
            }
        }
        const float t = rf[MB_RAYN_TFAR * N + i];
        if (!q->windowed || t > slot->outer)
            continue;
        args->valid[i] = 0;
        slot->t_first = fminf(slot->t_first, t);
        if (t > slot->t_outer) {
            slot->t_outer = t;
            slot->prim = prim;
            slot->u = u;
            slot->v = v;
        }
    }
}

/* Ray `slot` from org along dir, t in [0, tfar] (local frame). */
static void ray_set(struct RTCRayHit *rh, uint32_t slot, const float org[3], const float dir[3], float tfar)
{
    rh->ray.org_x = org[0], rh->ray.org_y = org[1], rh->ray.org_z = org[2];
    rh->ray.dir_x = dir[0], rh->ray.dir_y = dir[1], rh->ray.dir_z = dir[2];
    rh->ray.tnear = 0.0f;
    rh->ray.tfar = tfar;
    rh->ray.time = 0.0f;
    rh->ray.mask = MB_SCENE_MASK_HIGH; /* the floor is an AO occluder, not a surface to bake */
    rh->ray.id = slot;
    rh->ray.flags = 0;
    rh->hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh->hit.primID = RTC_INVALID_GEOMETRY_ID;
    rh->hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
}

/* Traces rays[0..count) for their nearest high-poly hits, one by one or as one rtcIntersect1M
 * stream, whose answer for each ray is rtcIntersect1's (bench_project checks it bit for bit on
 * every hit). */
static void trace_nearest(projection_query *q, struct RTCRayHit *rays, unsigned count)
{
    if (!q->streamed || count == 1) {
        for (unsigned i = 0; i < count; ++i)
            rtcIntersect1(q->scene->scene, &q->ctx, &rays[i]);
    } else if (count) {
        rtcIntersect1M(q->scene->scene, &q->ctx, rays, count, sizeof rays[0]);
    }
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

/* How far along the unit direction d from p (local frame) the line stays inside the cube
 * [-1, 1]^3, which holds every high-poly vertex (scene.h): 0 when it leaves at once or never
 * enters ahead. Past that distance no ray can meet the high poly. */
static float cube_exit(const float p[3], const float d[3])
{
    float exit = INFINITY;
    for (int c = 0; c < 3; ++c) {
        if (d[c] > 0)
            exit = fminf(exit, (1.0f - p[c]) / d[c]);
        else if (d[c] < 0)
            exit = fminf(exit, (-1.0f - p[c]) / d[c]);
        else if (fabsf(p[c]) > 1.0f)
            return 0.0f;
    }
    return exit > 0 ? exit : 0.0f;
}

/* The slot of one sample: its point and normal on the low poly, and its ray. Without a cage the
 * ray starts `outer` outside P (ray_front, cut where the line leaves the high poly's cube, so it
 * stays finite) and runs inward through P to ray_back beyond it. */
static void slot_start(const mb_projector *p, const mb_texel_sample *sample, float front, float back,
                       projection_slot *slot)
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
    float point[3];
    mb_scene_local_point(s, pw, point);
    for (int c = 0; c < 3; ++c)
        slot->toward[c] = (float)(n[c] / ln);
    slot->skipped = 0;
    slot->t_outer = -1.0f;
    slot->t_first = INFINITY;
    slot->prim = slot->prim_b = 0;
    slot->u = slot->v = slot->ub = slot->vb = 0;
    if (!p->cage) {
        slot->outer = fminf(front, cube_exit(point, slot->toward));
        for (int c = 0; c < 3; ++c) {
            slot->org[c] = point[c] + slot->outer * slot->toward[c];
            slot->dir[c] = -slot->toward[c];
        }
        slot->tfar = slot->outer + back;
        return;
    }
    memcpy(slot->org, point, sizeof point);
    double cw[3], d[3];
    interpolate_position(p->cage, sample->triangle, b, cw);
    for (int c = 0; c < 3; ++c)
        d[c] = pw[c] - cw[c];
    double len = sqrt(dot3(d, d));
    if (len > 1e-9 * (s->diagonal > 0 ? s->diagonal : 1.0)) {
        mb_scene_local_point(s, cw, slot->org);
        for (int c = 0; c < 3; ++c)
            slot->dir[c] = (float)(d[c] / len);
        slot->tfar = mb_scene_local_distance(s, len + (double)p->ray_back);
    } else {
        /* The cage touches the low poly here: search inward along the normal. */
        for (int c = 0; c < 3; ++c)
            slot->dir[c] = -slot->toward[c];
        slot->tfar = back;
    }
    /* The projection comes from the cage's side. */
    for (int c = 0; c < 3; ++c)
        slot->toward[c] = -slot->dir[c];
}

/* Up to this many samples are projected together. */
enum { MB_PROJECT_CHUNK = 64 };

/* The n <= MB_PROJECT_CHUNK covered samples samples[idx[0..n)]: all their rays (one a sample) in
 * one step, then each sample's choice between its outer and inner hits. */
static void project_chunk(const mb_projector *p, const mb_texel_sample *samples, const uint32_t *idx, uint32_t n,
                          mb_surface_hit *hits, uint8_t *found, uint64_t *rays, int streamed)
{
    const mb_scene *s = p->scene;
    projection_slot slots[MB_PROJECT_CHUNK];
    struct RTCRayHit rh[MB_PROJECT_CHUNK]; /* RTC_ALIGN(16) by declaration */
    projection_query q;
    rtcInitIntersectContext(&q.ctx);
    q.scene = s;
    q.slots = slots;
    q.ignore_back_faces = p->backface == MB_BACKFACE_IGNORE;
    q.windowed = !p->cage && p->rule == MB_PROJECTION_NEAREST;
    q.streamed = streamed;
    q.high_groups = p->high_groups;
    q.group = p->group;
    if (q.ignore_back_faces || q.windowed || q.high_groups)
        q.ctx.filter = projection_filter;
    const float front = mb_scene_local_distance(s, p->ray_front);
    const float back = mb_scene_local_distance(s, p->ray_back);
    /* FLIP prefers a front-facing hit to a back-facing one whatever their distances: the two
     * sides of a plate thinner than the search are otherwise a tie that rounding decides, and
     * the wrong side's light leaks into the bake. */
    const int prefer_front_facing = p->backface == MB_BACKFACE_FLIP;
    for (uint32_t k = 0; k < n; ++k) {
        slot_start(p, &samples[idx[k]], front, back, &slots[k]);
        ray_set(&rh[k], k, slots[k].org, slots[k].dir, slots[k].tfar);
    }
    trace_nearest(&q, rh, n);
    *rays += n;

    for (uint32_t k = 0; k < n; ++k) {
        projection_slot *sl = &slots[k];
        mb_surface_hit *hit = &hits[idx[k]];
        const int met = rh[k].hit.geomID == s->high_geometry;
        /* The two sides' distances from P (INFINITY for none); a cage or cage-first ray has one. */
        float tf = INFINITY, tb = INFINITY;
        if (q.windowed) {
            if (sl->t_outer >= 0)
                tf = sl->outer - sl->t_outer;
            if (met) {
                tb = rh[k].ray.tfar - sl->outer;
                sl->ub = rh[k].hit.u, sl->vb = rh[k].hit.v;
                sl->prim_b = mb_scene_triangle_of(s, rh[k].hit.primID, &sl->ub, &sl->vb);
            }
        } else if (met) {
            tf = rh[k].ray.tfar;
            sl->u = rh[k].hit.u, sl->v = rh[k].hit.v;
            sl->prim = mb_scene_triangle_of(s, rh[k].hit.primID, &sl->u, &sl->v);
        }
        mb_surface_hit outer_hit, inner_hit;
        int outer_away = 0, inner_away = 0;
        /* FLIP with a hit on both sides: both hits are made for the facing test, and kept. */
        const int made = prefer_front_facing && !isinf(tf) && !isinf(tb);
        if (made) {
            mb_surface_hit_from_triangle(s, sl->prim, sl->u, sl->v, &outer_hit);
            mb_surface_hit_from_triangle(s, sl->prim_b, sl->ub, sl->vb, &inner_hit);
            outer_away = faces_away(&outer_hit, sl->toward);
            inner_away = faces_away(&inner_hit, sl->toward);
        }
        /* Nearest wins, a tie goes to the outer side, and under FLIP facing comes first. */
        const int take_inner = isinf(tf) ? 1 : isinf(tb) ? 0 : outer_away != inner_away ? outer_away : tb < tf;
        const float t = take_inner ? tb : tf;
        /* CAGE_FIRST takes the first hit outside P when there is one, else the inner nearest. */
        const int differs = q.windowed && !isinf(tf) && (take_inner || sl->t_first < sl->t_outer);
        found[idx[k]] = 0;
        hit->backfacing = sl->skipped;
        hit->outside_in_differs = 0;
        if (isinf(t))
            continue;
        if (made)
            *hit = take_inner ? inner_hit : outer_hit;
        else if (take_inner)
            mb_surface_hit_from_triangle(s, sl->prim_b, sl->ub, sl->vb, hit);
        else
            mb_surface_hit_from_triangle(s, sl->prim, sl->u, sl->v, hit);
        hit->outside_in_differs = differs;
        if (p->backface == MB_BACKFACE_IGNORE) {
            hit->backfacing = sl->skipped;
        } else if (faces_away(hit, sl->toward)) {
            hit->backfacing = 1;
            if (p->backface == MB_BACKFACE_FLIP)
                for (int c = 0; c < 3; ++c) {
                    hit->shading_normal[c] = -hit->shading_normal[c];
                    hit->geometric_normal[c] = -hit->geometric_normal[c];
                }
        }
        found[idx[k]] = 1;
    }
}

/* Projects the covered samples of samples[0..count), MB_PROJECT_CHUNK at a time, counting them
 * into *tally (when given). */
static void project_covered(const mb_projector *p, const mb_texel_sample *samples, size_t count,
                            mb_surface_hit *hits, uint8_t *found, uint64_t *rays, mb_projection_tally *tally,
                            int streamed)
{
    uint32_t idx[MB_PROJECT_CHUNK];
    uint32_t n = 0;
    for (size_t i = 0; i <= count; ++i) {
        if (i < count) {
            found[i] = 0;
            if (samples[i].triangle != MB_NO_TRIANGLE)
                idx[n++] = (uint32_t)i;
        }
        if (!n || (n < MB_PROJECT_CHUNK && i < count))
            continue;
        project_chunk(p, samples, idx, n, hits, found, rays, streamed);
        for (uint32_t k = 0; k < n && tally; ++k) {
            tally->samples++;
            tally->met += (uint64_t)(found[idx[k]] || hits[idx[k]].backfacing);
            tally->backfacing += (uint64_t)hits[idx[k]].backfacing;
            tally->outside_in_differs += (uint64_t)hits[idx[k]].outside_in_differs;
        }
        n = 0;
    }
}

void mb_project_samples(const mb_projector *p, const mb_texel_sample *samples, size_t count, mb_surface_hit *hits,
                        uint8_t *found, uint64_t *rays, mb_projection_tally *tally)
{
    project_covered(p, samples, count, hits, found, rays, tally, 0);
}

void mb_project_samples_streamed(const mb_projector *p, const mb_texel_sample *samples, size_t count,
                                 mb_surface_hit *hits, uint8_t *found, uint64_t *rays, mb_projection_tally *tally)
{
    project_covered(p, samples, count, hits, found, rays, tally, 1);
}

int mb_project_sample(const mb_projector *p, const mb_texel_sample *sample, mb_surface_hit *hit, uint64_t *rays)
{
    const uint32_t first = 0;
    uint8_t found = 0;
    project_chunk(p, sample, &first, 1, hit, &found, rays, 0);
    return found;
}

/* Welded vertex of each vertex (by exact position), so splits along UV seams or normal
 * discontinuities, which exporters make differently for a cage and its low poly, do not count
 * as different topology. */
static uint32_t *weld_of(const mb_mesh *m, mb_error *err)
{
    uint32_t *canon = malloc((m->vertex_count ? m->vertex_count : 1) * sizeof *canon);
    if (!canon) {
        mb_error_set(err, MB_ERR_NOMEM, "cage: out of memory welding %zu vertices", m->vertex_count);
        return NULL;
    }
    if (mb_weld_positions(m->positions, m->vertex_count, canon, err) != MB_OK) {
        free(canon);
        return NULL;
    }
    return canon;
}

mb_result mb_cage_check(const mb_mesh *low, const mb_mesh *cage, mb_error *err)
{
    if (cage->triangle_count != low->triangle_count)
        return mb_error_set(err, MB_ERR_INPUT,
                            "cage: %zu triangles, but the low poly has %zu (a cage needs the low poly's topology)",
                            cage->triangle_count, low->triangle_count);
    mb_result r = mb_mesh_validate(cage, "cage", 0, err);
    if (r != MB_OK)
        return r;
    uint32_t *low_weld = weld_of(low, err), *cage_weld = weld_of(cage, err);
    uint32_t *to_cage = malloc((low->vertex_count ? low->vertex_count : 1) * sizeof *to_cage);
    uint32_t *to_low = malloc((cage->vertex_count ? cage->vertex_count : 1) * sizeof *to_low);
    if (!low_weld || !cage_weld || !to_cage || !to_low) {
        r = err && err->message[0] ? MB_ERR_NOMEM
                                   : mb_error_set(err, MB_ERR_NOMEM, "cage: out of memory checking its topology");
        goto done;
    }
    /* The welded vertices of the two meshes must correspond one to one, corner by corner. */
    memset(to_cage, 0xff, low->vertex_count * sizeof *to_cage);
    memset(to_low, 0xff, cage->vertex_count * sizeof *to_low);
    for (size_t f = 0; f < low->triangle_count && r == MB_OK; ++f)
        for (int k = 0; k < 3; ++k) {
            uint32_t a = low_weld[low->indices[3 * f + k]], c = cage_weld[cage->indices[3 * f + k]];
            if (to_cage[a] == UINT32_MAX && to_low[c] == UINT32_MAX) {
                to_cage[a] = c;
                to_low[c] = a;
            } else if (to_cage[a] != c || to_low[c] != a) {
                const uint32_t *lt = low->indices + 3 * f, *ct = cage->indices + 3 * f;
                r = mb_error_set(err, MB_ERR_INPUT,
                                 "cage: triangle %zu (vertices %u %u %u) does not connect like the low poly's "
                                 "(vertices %u %u %u): a cage needs the low poly's topology and triangle "
                                 "order (export both from one mesh)",
                                 f, ct[0], ct[1], ct[2], lt[0], lt[1], lt[2]);
                break;
            }
        }
done:
    free(low_weld);
    free(cage_weld);
    free(to_cage);
    free(to_low);
    return r;
}

size_t mb_cage_vertices_not_enclosing(const mb_mesh *low, const mb_mesh *cage, const float *low_normals)
{
    double lo[3], hi[3];
    const double tolerance = 1e-6 * mb_mesh_bounds(low, lo, hi);
    uint8_t *seen = calloc(low->vertex_count ? low->vertex_count : 1, 1);
    if (!seen)
        return 0;
    size_t count = 0;
    /* Corner by corner: the cage's vertex numbering may differ from the low poly's. */
    for (size_t i = 0; i < 3 * low->triangle_count; ++i) {
        uint32_t v = low->indices[i], w = cage->indices[i];
        if (seen[v])
            continue;
        seen[v] = 1;
        double offset = 0;
        for (int c = 0; c < 3; ++c)
            offset += (cage->positions[3 * (size_t)w + c] - low->positions[3 * (size_t)v + c]) *
                      low_normals[3 * (size_t)v + c];
        count += !(offset > tolerance);
    }
    free(seen);
    return count;
}
