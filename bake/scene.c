/* scene.c - the Embree device and the high poly's scene: re-centring, geometry, build. */
#include "bake/scene.h"

#include "bake/budget.h"
#include "mesh/orientation.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void scene_error_callback(void *user, enum RTCError code, const char *str)
{
    mb_scene *s = user;
    /* Only the first message is kept: later ones are usually consequences of it. */
    if (!atomic_flag_test_and_set(&s->error_taken))
        snprintf(s->device_error, sizeof s->device_error, "embree error %d: %s", (int)code,
                 str ? str : "(no message)");
}

static bool scene_memory_callback(void *user, ssize_t bytes, bool post)
{
    (void)post;
    mb_scene *s = user;
    long long now = atomic_fetch_add(&s->embree_bytes, (long long)bytes) + (long long)bytes;
    long long peak = atomic_load(&s->embree_peak_bytes);
    while (now > peak && !atomic_compare_exchange_weak(&s->embree_peak_bytes, &peak, now)) {
    }
    return true; /* never refuse an allocation: failures surface as Embree errors */
}

static bool scene_progress_callback(void *user, double n)
{
    mb_scene *s = user;
    mb_throttle_report(&s->progress, n, 0);
    if (s->cancel && s->cancel(s->cancel_user)) {
        atomic_store(&s->cancelled, 1);
        return false; /* Embree stops the build with RTC_ERROR_CANCELLED */
    }
    return true;
}

/* The error for a failed Embree call: the device's message if it sent one. */
static mb_result scene_fail(mb_scene *s, mb_error *err, const char *what)
{
    mb_result r = mb_error_set(err, MB_ERR_FAILED, "embree: %s failed: %s", what,
                               s->device_error[0] ? s->device_error
                                                  : "no message (out of memory?)");
    mb_scene_free(s);
    return r;
}

static unsigned scene_add_floor(mb_scene *s)
{
    RTCGeometry g = rtcNewGeometry(s->device, RTC_GEOMETRY_TYPE_QUAD);
    if (!g)
        return RTC_INVALID_GEOMETRY_ID;
    /* "Infinite" for AO purposes: a ray leaving the high poly at under ~0.06 degrees above the
     * horizon would miss it, a negligible cosine weight. */
    float e = (float)(1000.0 * (s->diagonal > 0 ? s->diagonal / s->scale : 1.0));
    float y = (float)s->min_y;
    float *v = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                       3 * sizeof(float), 4);
    unsigned *q = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT4,
                                          4 * sizeof(unsigned), 1);
    if (!v || !q) {
        rtcReleaseGeometry(g);
        return RTC_INVALID_GEOMETRY_ID;
    }
    const float corners[12] = {-e, y, -e, -e, y, e, e, y, e, e, y, -e}; /* counter-clockwise from +y */
    memcpy(v, corners, sizeof corners);
    q[0] = 0, q[1] = 1, q[2] = 2, q[3] = 3;
    rtcSetGeometryMask(g, MB_SCENE_MASK_FLOOR);
    rtcCommitGeometry(g);
    unsigned id = rtcAttachGeometry(s->scene, g);
    rtcReleaseGeometry(g);
    return id;
}

mb_result mb_scene_create(mb_scene *s, const mb_mesh *high, const mb_scene_options *opts,
                          mb_error *err)
{
    mb_scene_options defaults = {0};
    if (!opts)
        opts = &defaults;
    memset(s, 0, sizeof *s);
    atomic_flag_clear(&s->error_taken);
    atomic_init(&s->embree_bytes, 0);
    atomic_init(&s->embree_peak_bytes, 0);
    atomic_init(&s->cancelled, 0);
    s->high_geometry = s->floor_geometry = RTC_INVALID_GEOMETRY_ID;
    if (!high || high->triangle_count == 0 || high->vertex_count == 0)
        return mb_error_set(err, MB_ERR_INPUT, "high poly: no triangles");
    if (high->triangle_count > UINT32_MAX / 4 || high->vertex_count > UINT32_MAX / 4)
        return mb_error_set(err, MB_ERR_INPUT, "high poly: too many triangles for Embree");
    /* Refused before the first allocation of the scene, with what it would need. */
    char what[96];
    snprintf(what, sizeof what, "high poly: the scene of %zu triangles", high->triangle_count);
    mb_result fits = mb_memory_check(what, mb_budget_scene_bytes(high), err);
    if (fits != MB_OK)
        return fits;
    s->mesh = high;
    mb_throttle_start(&s->progress, opts->progress, opts->progress_user, "scene");
    s->cancel = opts->cancel;
    s->cancel_user = opts->cancel_user;

    /* Explicit configuration: a user's ~/.embree3 must not change threads or ISA silently. */
    char config[128];
    int n = snprintf(config, sizeof config, "threads=%d,verbose=0", opts->threads > 0 ? opts->threads : 0);
    if (opts->isa && opts->isa[0])
        snprintf(config + n, sizeof config - (size_t)n, ",isa=%s", opts->isa);
    s->device = rtcNewDevice(config);
    if (!s->device)
        return mb_error_set(err, MB_ERR_FAILED, "embree: cannot create a device with \"%s\" (error %d)",
                            config, (int)rtcGetDeviceError(NULL));
    rtcSetDeviceErrorFunction(s->device, scene_error_callback, s);
    rtcSetDeviceMemoryMonitorFunction(s->device, scene_memory_callback, s);

    /* Re-centre and rescale in double, then round once to float. */
    double lo[3], hi[3];
    s->diagonal = mb_mesh_bounds(high, lo, hi);
    for (int c = 0; c < 3; ++c)
        s->centre[c] = 0.5 * (lo[c] + hi[c]);
    int exponent = 0;
    /* frexp gives diagonal = m * 2^e with m in [0.5, 1): 2^e is the power of two above it. */
    if (s->diagonal > 0 && isfinite(s->diagonal))
        frexp(s->diagonal, &exponent);
    s->scale = ldexp(1.0, exponent);
    s->min_y = (lo[1] - s->centre[1]) / s->scale;
    /* 16 bytes of readable padding after the last float3: Embree loads vertices with SSE. */
    s->vertices = malloc((3 * high->vertex_count + 4) * sizeof(float));
    if (!s->vertices) {
        mb_scene_free(s);
        return mb_error_set(err, MB_ERR_NOMEM, "high poly: out of memory for %zu vertices",
                            high->vertex_count);
    }
    for (size_t i = 0; i < 3 * high->vertex_count; ++i)
        s->vertices[i] = (float)((high->positions[i] - s->centre[i % 3]) / s->scale);
    memset(s->vertices + 3 * high->vertex_count, 0, 4 * sizeof(float));

    if (high->normals) {
        s->shading_normals = high->normals;
    } else if (high->face_normals) {
        s->shading_normals = NULL;
        s->face_normals = high->face_normals;
    } else {
        s->shading_normals = malloc(3 * high->vertex_count * sizeof(float));
        if (!s->shading_normals) {
            mb_scene_free(s);
            return mb_error_set(err, MB_ERR_NOMEM, "high poly: out of memory for normals");
        }
        s->owns_shading_normals = 1;
        mb_result r = mb_mesh_vertex_normals(high, s->shading_normals, err);
        if (r != MB_OK) {
            mb_scene_free(s);
            return r;
        }
    }

    if (opts->orient) {
        if (!(s->part_state = malloc(high->triangle_count))) {
            mb_scene_free(s);
            return mb_error_set(err, MB_ERR_NOMEM, "high poly: out of memory for its parts' orientation");
        }
        size_t closed = 0;
        mb_result r = mb_mesh_part_orientation(high, s->part_state, &closed, &s->inside_out_count, err);
        if (r != MB_OK) {
            mb_scene_free(s);
            return r;
        }
        if (!closed) { /* every part open: every hit kept as it is, nothing to look up */
            free(s->part_state);
            s->part_state = NULL;
        }
    }

    s->scene = rtcNewScene(s->device);
    if (!s->scene)
        return scene_fail(s, err, "rtcNewScene");
    /* Robust: rays must not leak through shared edges of a sculpt (it forces the static builder).
     * Context filters: projection rays may carry one (project.c skips back faces with it); rays
     * without one (every AO ray) are not affected. */
    if (opts->bvh & ~(MB_SCENE_NOT_ROBUST | MB_SCENE_COMPACT | MB_SCENE_TRIANGLES | MB_SCENE_QUALITY_MASK)) {
        mb_scene_free(s);
        return mb_error_set(err, MB_ERR_USAGE, "scene: unknown BVH flags 0x%x", opts->bvh);
    }
    rtcSetSceneFlags(s->scene, (enum RTCSceneFlags)(((opts->bvh & MB_SCENE_NOT_ROBUST) ? RTC_SCENE_FLAG_NONE
                                                                                       : RTC_SCENE_FLAG_ROBUST) |
                                                    ((opts->bvh & MB_SCENE_COMPACT) ? RTC_SCENE_FLAG_COMPACT
                                                                                    : RTC_SCENE_FLAG_NONE) |
                                                    RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION));
    const unsigned q = opts->bvh & MB_SCENE_QUALITY_MASK;
    const enum RTCBuildQuality quality = q == MB_SCENE_QUALITY_LOW    ? RTC_BUILD_QUALITY_LOW
                                         : q == MB_SCENE_QUALITY_HIGH ? RTC_BUILD_QUALITY_HIGH
                                                                      : RTC_BUILD_QUALITY_MEDIUM;
    rtcSetSceneBuildQuality(s->scene, quality);
    if (opts->progress || opts->cancel)
        rtcSetSceneProgressMonitorFunction(s->scene, scene_progress_callback, s);

    /* Quads when at least half of the triangles pair up: then fewer primitives outweigh the
     * lone triangles' idle second halves (a scene of lone triangles only as quads traces about
     * 5% slower than as triangles, on 4M-triangle Suzanne). */
    if (!(opts->bvh & MB_SCENE_TRIANGLES)) {
        mb_result r = mb_quads_pair(high->indices, high->triangle_count, high->vertex_count, s->vertices, &s->quads,
                                     err);
        if (r != MB_OK) {
            mb_scene_free(s);
            return r;
        }
        if (4 * s->quads.pairs < high->triangle_count)
            mb_quads_free(&s->quads);
    }
    RTCGeometry g = rtcNewGeometry(s->device, s->quads.count ? RTC_GEOMETRY_TYPE_QUAD : RTC_GEOMETRY_TYPE_TRIANGLE);
    if (!g)
        return scene_fail(s, err, "rtcNewGeometry");
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, s->vertices, 0,
                               3 * sizeof(float), high->vertex_count);
    /* The mesh's triangle indices are shared, not copied: 12 bytes a triangle saved. */
    if (s->quads.count)
        rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT4, s->quads.indices, 0,
                                   4 * sizeof(uint32_t), s->quads.count);
    else
        rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, high->indices, 0,
                                   3 * sizeof(uint32_t), high->triangle_count);
    rtcSetGeometryMask(g, MB_SCENE_MASK_HIGH);
    /* The scene's quality alone does not reach the builder: with LOW, Embree builds a two-level
     * BVH whose per-geometry builder follows the geometry's quality. */
    rtcSetGeometryBuildQuality(g, quality);
    rtcCommitGeometry(g);
    s->high_geometry = rtcAttachGeometry(s->scene, g);
    rtcReleaseGeometry(g);
    if (s->high_geometry == RTC_INVALID_GEOMETRY_ID || s->device_error[0])
        return scene_fail(s, err, "the high poly's geometry");

    if (opts->floor) {
        s->floor_geometry = scene_add_floor(s);
        if (s->floor_geometry == RTC_INVALID_GEOMETRY_ID || s->device_error[0])
            return scene_fail(s, err, "the floor geometry");
    }
    return MB_OK;
}

mb_result mb_scene_build(mb_scene *s, mb_error *err)
{
    if (!s->scene)
        return mb_error_set(err, MB_ERR_FAILED, "embree: no scene to build");
    mb_throttle_report(&s->progress, 0, 1);
    rtcCommitScene(s->scene);
    if (atomic_load(&s->cancelled)) {
        mb_scene_free(s);
        return mb_error_set(err, MB_ERR_FAILED, "bake: cancelled");
    }
    if (s->device_error[0] || rtcGetDeviceError(s->device) != RTC_ERROR_NONE)
        return scene_fail(s, err, "the scene build (rtcCommitScene)");
    mb_throttle_report(&s->progress, 1, 1);
    return MB_OK;
}

void mb_scene_free(mb_scene *s)
{
    if (!s)
        return;
    if (s->scene)
        rtcReleaseScene(s->scene);
    if (s->device)
        rtcReleaseDevice(s->device);
    free(s->vertices);
    mb_quads_free(&s->quads);
    if (s->owns_shading_normals)
        free(s->shading_normals);
    free(s->part_state);
    memset(s, 0, sizeof *s);
    s->high_geometry = s->floor_geometry = RTC_INVALID_GEOMETRY_ID;
}

void mb_scene_options_of_bake(const mb_bake_options *opts, int threads, mb_scene_options *so)
{
    memset(so, 0, sizeof *so);
    so->threads = threads;
    so->floor = opts->floor;
    so->bvh = opts->bvh == MB_BVH_LOW ? MB_SCENE_QUALITY_LOW : opts->bvh == MB_BVH_HIGH ? MB_SCENE_QUALITY_HIGH : 0;
    so->orient = opts->backface == MB_BACKFACE_AUTO;
    so->progress = opts->progress;
    so->progress_user = opts->progress_user;
    so->cancel = opts->cancel;
    so->cancel_user = opts->cancel_user;
}

/* ---------------------------------------------------------------- mb_high_scene (maskbake.h) */

int mb_bake_options_same_scene(const mb_bake_options *a, const mb_bake_options *b)
{
    /* The frame depends on the mesh alone; the floor, the BVH build and whether the parts'
     * orientation is read are the per-bake options that change the scene. Keep this in step
     * with mb_scene_options_of_bake. */
    return !a->floor == !b->floor && a->bvh == b->bvh &&
           (a->backface == MB_BACKFACE_AUTO) == (b->backface == MB_BACKFACE_AUTO);
}

mb_result mb_high_scene_build(const mb_mesh *high, const mb_bake_options *opts, mb_high_scene **out,
                              mb_error *err)
{
    mb_bake_options defaults;
    memset(&defaults, 0, sizeof defaults);
    if (!opts)
        opts = &defaults;
    if (!out)
        return mb_error_set(err, MB_ERR_USAGE, "high poly: no scene pointer");
    *out = NULL;
    if (!high)
        return mb_error_set(err, MB_ERR_USAGE, "high poly: none given for a scene");
    mb_high_scene *hs = calloc(1, sizeof *hs);
    if (!hs)
        return mb_error_set(err, MB_ERR_NOMEM, "high poly: out of memory for a scene");
    mb_scene_options so;
    mb_scene_options_of_bake(opts, opts->threads, &so);
    const double t0 = mb_seconds_now();
    mb_result r = mb_mesh_validate(high, "high poly", 0, err);
    if (r == MB_OK && (r = mb_scene_create(&hs->scene, high, &so, err)) == MB_OK)
        r = mb_scene_build(&hs->scene, err);
    hs->seconds_build = mb_seconds_now() - t0;
    if (r != MB_OK) {
        free(hs);
        return r;
    }
    /* The progress and cancel callbacks were the building bake's: a later bake must not call them. */
    hs->scene.progress.fn = NULL;
    hs->scene.cancel = NULL;
    hs->shape = *opts;
    hs->shape.progress = NULL, hs->shape.cancel = NULL, hs->shape.cage = NULL, hs->shape.scene = NULL;
    *out = hs;
    return MB_OK;
}

double mb_high_scene_build_seconds(const mb_high_scene *hs)
{
    return hs ? hs->seconds_build : 0.0;
}

size_t mb_high_scene_bytes(const mb_high_scene *hs)
{
    if (!hs)
        return 0;
    const mb_scene *s = &hs->scene;
    const long long embree = atomic_load((atomic_llong *)&s->embree_bytes);
    const size_t v = s->mesh ? s->mesh->vertex_count : 0;
    return (size_t)(embree > 0 ? embree : 0) + (3 * v + 4) * sizeof(float) +
           (s->owns_shading_normals ? 3 * v * sizeof(float) : 0) +
           (s->part_state && s->mesh ? s->mesh->triangle_count : 0);
}

void mb_high_scene_free(mb_high_scene *hs)
{
    if (!hs)
        return;
    mb_scene_free(&hs->scene);
    free(hs);
}
