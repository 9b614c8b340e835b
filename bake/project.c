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
    hit->extent = (float)extent;
    hit->backfacing = 0;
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

/* One sample's projection in flight: where its rays start and go, and what they met. */
typedef struct projection_slot {
    float org[3], dir[3];   /* no cage: P and N; with a cage: C and the direction C -> P */
    float tfar;             /* with a cage: the cage ray's reach */
    float toward[3];        /* the side the projection comes from (back-face test) */
    float tf, tb;           /* the front (or cage) and back rays' distances, INFINITY on a miss */
    uint32_t prim, prim_b;
    float u, v, ub, vb;
    mb_surface_hit front_hit; /* FLIP: the front ray's hit, made for the back-face test */
    int front_made;           /* front_hit holds it */
    int front_away;         /* FLIP: the front hit is back-facing */
    int skipped;            /* IGNORE: a back-facing hit was passed over */
} projection_slot;

/* A projection query: Embree hands this pointer to the context filter, which reads the rest. */
typedef struct projection_query {
    struct RTCIntersectContext ctx; /* first member, so the filter can cast back */
    const mb_scene *scene;
    projection_slot *slots;         /* a ray's id is its sample's slot */
    int streamed;                   /* rtcIntersect1M streams, not rtcIntersect1 for each ray */
} projection_query;

/* RTCRayN is structure-of-arrays (org x y z, tnear, dir x y z, time, tfar, mask, id, flags),
 * each field N wide; rtcore_ray.h's RTCRayN accessors exist for C++ only. */
enum { MB_RAYN_ID = 10 };

/* Context filter of MB_BACKFACE_IGNORE: rejecting a candidate makes Embree continue the
 * traversal, so the nearest front-facing hit (if any) is what the query returns. */
static void skip_back_faces(const struct RTCFilterFunctionNArguments *args)
{
    projection_query *q = (projection_query *)args->context;
    /* RTCHitN is structure-of-arrays too: Ng x, y, z, u, v, primID, ... each N wide. */
    const float *f = (const float *)args->hit;
    const unsigned *w = (const unsigned *)args->hit;
    const unsigned *ray = (const unsigned *)args->ray;
    const unsigned N = args->N;
    for (unsigned i = 0; i < N; ++i) {
        if (!args->valid[i])
            continue;
        projection_slot *slot = &q->slots[ray[MB_RAYN_ID * N + i]];
        mb_surface_hit h;
        mb_surface_hit_from_triangle(q->scene, w[5 * N + i], f[3 * N + i], f[4 * N + i], &h);
        if (faces_away(&h, slot->toward)) {
            args->valid[i] = 0;
            slot->skipped = 1;
        }
    }
}

/* Ray `slot` from org along sign * dir (sign +-1: exact), t in [0, tfar] (local frame). */
static void ray_set(struct RTCRayHit *rh, uint32_t slot, const float org[3], const float dir[3], float sign,
                    float tfar)
{
    rh->ray.org_x = org[0], rh->ray.org_y = org[1], rh->ray.org_z = org[2];
    rh->ray.dir_x = sign * dir[0], rh->ray.dir_y = sign * dir[1], rh->ray.dir_z = sign * dir[2];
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

/* The distance of a traced ray's hit (INFINITY on a miss) and its triangle and barycentrics. */
static float ray_result(const mb_scene *s, const struct RTCRayHit *rh, uint32_t *prim, float *u, float *v)
{
    if (rh->hit.geomID != s->high_geometry)
        return INFINITY;
    *prim = rh->hit.primID;
    *u = rh->hit.u;
    *v = rh->hit.v;
    return rh->ray.tfar;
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

/* The slot of one sample: its point and normal on the low poly, and with a cage, its cage ray. */
static void slot_start(const mb_projector *p, const mb_texel_sample *sample, projection_slot *slot)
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
    mb_scene_local_point(s, pw, slot->org);
    for (int c = 0; c < 3; ++c)
        slot->dir[c] = (float)(n[c] / ln);
    memcpy(slot->toward, slot->dir, sizeof slot->dir);
    slot->skipped = 0;
    slot->front_away = slot->front_made = 0;
    slot->tf = slot->tb = INFINITY;
    slot->prim = slot->prim_b = 0;
    slot->u = slot->v = slot->ub = slot->vb = 0;
    if (!p->cage)
        return;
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
            slot->dir[c] = -slot->dir[c];
        slot->tfar = mb_scene_local_distance(s, p->ray_back);
    }
    /* The projection comes from the cage's side. */
    for (int c = 0; c < 3; ++c)
        slot->toward[c] = -slot->dir[c];
}

/* Up to this many samples are projected together. */
enum { MB_PROJECT_CHUNK = 64 };

/* The n <= MB_PROJECT_CHUNK covered samples samples[idx[0..n)]: all their first rays (the front
 * ray, or the cage ray) in one stream, then all their back rays in another, then each sample's
 * choice between its two hits. */
static void project_chunk(const mb_projector *p, const mb_texel_sample *samples, const uint32_t *idx, uint32_t n,
                          mb_surface_hit *hits, uint8_t *found, uint64_t *rays, int streamed)
{
    const mb_scene *s = p->scene;
    projection_slot slots[MB_PROJECT_CHUNK];
    struct RTCRayHit rh[MB_PROJECT_CHUNK]; /* RTC_ALIGN(16) by declaration */
    projection_query q;
    rtcInitIntersectContext(&q.ctx);
    if (p->backface == MB_BACKFACE_IGNORE)
        q.ctx.filter = skip_back_faces;
    q.scene = s;
    q.slots = slots;
    q.streamed = streamed;
    const float front = mb_scene_local_distance(s, p->ray_front);
    const float back = mb_scene_local_distance(s, p->ray_back);
    /* FLIP prefers a front-facing hit to a back-facing one whatever their distances: the two
     * sides of a plate thinner than the search are otherwise a tie that rounding decides, and
     * the wrong side's light leaks into the bake. */
    const int prefer_front_facing = p->backface == MB_BACKFACE_FLIP;
    for (uint32_t k = 0; k < n; ++k)
        slot_start(p, &samples[idx[k]], &slots[k]);

    unsigned m = 0;
    for (uint32_t k = 0; k < n; ++k) {
        const projection_slot *sl = &slots[k];
        if (p->cage)
            ray_set(&rh[m++], k, sl->org, sl->dir, 1.0f, sl->tfar);
        else if (front > 0)
            ray_set(&rh[m++], k, sl->org, sl->dir, 1.0f, front);
    }
    trace_nearest(&q, rh, m);
    for (unsigned r = 0; r < m; ++r) {
        projection_slot *sl = &slots[rh[r].ray.id];
        sl->tf = ray_result(s, &rh[r], &sl->prim, &sl->u, &sl->v);
    }
    *rays += m;

    if (!p->cage && back > 0) {
        m = 0;
        for (uint32_t k = 0; k < n; ++k) {
            projection_slot *sl = &slots[k];
            if (prefer_front_facing && !isinf(sl->tf)) {
                mb_surface_hit_from_triangle(s, sl->prim, sl->u, sl->v, &sl->front_hit);
                sl->front_made = 1;
                sl->front_away = faces_away(&sl->front_hit, sl->toward);
            }
            /* Otherwise only a nearer back hit can win: the front hit's distance bounds the back
             * ray, which makes it nearly free where the high poly lies on or just outside the
             * low. */
            const float back_far = sl->tf < back && !sl->front_away ? sl->tf : back;
            ray_set(&rh[m++], k, sl->org, sl->dir, -1.0f, back_far);
        }
        trace_nearest(&q, rh, m);
            for (unsigned r = 0; r < m; ++r) {
            projection_slot *sl = &slots[rh[r].ray.id];
            sl->tb = ray_result(s, &rh[r], &sl->prim_b, &sl->ub, &sl->vb);
        }
        *rays += m;
    }

    for (uint32_t k = 0; k < n; ++k) {
        projection_slot *sl = &slots[k];
        mb_surface_hit *hit = &hits[idx[k]];
        float t = sl->tf;
        /* The winner's hit, when the back-face test already made it. */
        const mb_surface_hit *made = sl->front_made ? &sl->front_hit : NULL;
        mb_surface_hit back_hit;
        if (!p->cage) {
            int back_away = 0;
            if (prefer_front_facing && !isinf(sl->tb)) {
                mb_surface_hit_from_triangle(s, sl->prim_b, sl->ub, sl->vb, &back_hit);
                back_away = faces_away(&back_hit, sl->toward);
            }
            const float tf = sl->tf, tb = sl->tb;
            const int take_back = isinf(tf) ? 1 : isinf(tb) ? 0 : sl->front_away != back_away ? sl->front_away : tb < tf;
            if (take_back) {
                sl->prim = sl->prim_b;
                sl->u = sl->ub;
                sl->v = sl->vb;
                t = tb;
                made = prefer_front_facing && !isinf(tb) ? &back_hit : NULL;
            }
        }
        found[idx[k]] = 0;
        hit->backfacing = sl->skipped;
        if (isinf(t))
            continue;
        if (made)
            *hit = *made;
        else
            mb_surface_hit_from_triangle(s, sl->prim, sl->u, sl->v, hit);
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
