/* scene.h - the Embree device and scene of the high poly (internal to bake/).
 *
 * The high poly is traced in a unit frame: local = (world - centre) / scale, where centre is its
 * bounding-box centre and scale the power of two above its bounding-box diagonal (so the
 * diagonal is in [scale/2, scale) and every local coordinate within (-1/2, 1/2)). Both steps are
 * done in double and rounded once to float; dividing by a power of two is exact, so a mesh
 * scaled by 2^k traces bit for bit like the original. Float precision, Embree's arithmetic and
 * every offset (ao.h) therefore depend on the mesh's shape only, not on its units or on where it
 * sits in the world, and no float under- or overflows at any scale a double holds.
 * Every position exchanged with the scene (mb_surface_hit, mb_scene_vertex) is in this frame;
 * distances cross with mb_scene_local_distance (world = local * scale + centre).
 *
 * The low poly is never part of the scene. An optional floor (a large quad at the high poly's
 * lowest y, facing +y) occludes AO rays only: it carries geometry mask MB_SCENE_MASK_FLOOR, and
 * projection rays use MB_SCENE_MASK_HIGH so they never stop on it.
 */
#ifndef MB_BAKE_SCENE_H
#define MB_BAKE_SCENE_H

#include "maskbake.h"

#include "bake/quads.h"
#include "bake/throttle.h"

#include <embree3/rtcore.h>
#include <stdatomic.h>

#define MB_SCENE_MASK_HIGH 0x1u
#define MB_SCENE_MASK_FLOOR 0x2u

/* mb_scene_options.bvh: how Embree builds the BVH; zero is the default (robust, MEDIUM quality,
 * leaves holding vertex copies, the triangles paired into quads where at least half pair up),
 * which bench_bvh measured as the lowest build + trace time at the default 2048².
 * Under RTC_SCENE_FLAG_ROBUST Embree builds HIGH as MEDIUM (no spatial splits); LOW is its
 * Morton builder either way. */
#define MB_SCENE_NOT_ROBUST 0x1u      /* drop RTC_SCENE_FLAG_ROBUST: measurements only, since robust
                                         mode keeps rays from leaking through shared edges */
#define MB_SCENE_COMPACT 0x2u         /* RTC_SCENE_FLAG_COMPACT: leaves index the shared vertices
                                         instead of copying them (less memory, slower rays) */
#define MB_SCENE_TRIANGLES 0x4u       /* trace the high poly's triangles as they are, never paired
                                         into quads (bake/quads.h): measurements and tests */
#define MB_SCENE_QUALITY_LOW 0x10u    /* RTC_BUILD_QUALITY_LOW */
#define MB_SCENE_QUALITY_MEDIUM 0x20u /* RTC_BUILD_QUALITY_MEDIUM (also when no quality is set) */
#define MB_SCENE_QUALITY_HIGH 0x30u   /* RTC_BUILD_QUALITY_HIGH */
#define MB_SCENE_QUALITY_MASK 0x30u

typedef struct mb_scene_options {
    int threads;        /* Embree build threads; 0 -> let Embree decide (all cores) */
    const char *isa;    /* Embree ISA pin ("sse4.2", "avx2", "avx512"...), NULL = best available;
                           pin it when bit-identical results are compared across machines */
    int floor;          /* nonzero: add the AO-only floor quad */
    unsigned bvh;       /* MB_SCENE_* flags above; 0 = the default */
    int orient;         /* nonzero: find the high poly's closed parts and their sides (part_state) */
    /* Build progress (stage "scene"), rate-limited to about 10 calls a second, one at a time. */
    mb_progress_fn progress;
    void *progress_user;
    /* Polled during the build; nonzero stops it (mb_scene_build: MB_ERR_FAILED "bake: cancelled"). */
    int (*cancel)(void *user);
    void *cancel_user;
} mb_scene_options;

/* Scene state; create with mb_scene_create, trace after mb_scene_build, release with
 * mb_scene_free. Read-only (and safe to share between threads) once built. */
typedef struct mb_scene {
    RTCDevice device;
    RTCScene scene;
    const mb_mesh *mesh;      /* the high poly (caller-owned, must outlive the scene) */
    double centre[3];         /* bounding-box centre subtracted from every position */
    double scale;             /* power of two > diagonal (1 for a point): local = (world - centre) / scale */
    double diagonal;          /* bounding-box diagonal of the high poly, world units */
    double min_y;             /* lowest y of the high poly, local frame */
    float *vertices;          /* 3 * vertex_count local floats + 16 bytes of padding */
    float *shading_normals;   /* 3 * vertex_count: mesh normals, or computed vertex normals */
    int owns_shading_normals;
    const float *face_normals; /* 3 * triangle_count, the mesh's (shading_normals then NULL), or NULL */
    /* With mb_scene_options.orient: part_state[t] = the MB_PART_* of high triangle t's part
     * (mesh/orientation.h), NULL when no part is closed; the triangles of inside-out parts. */
    uint8_t *part_state;
    size_t inside_out_count;
    unsigned high_geometry;   /* geomID of the high poly */
    /* The high poly's geometry is quads (count nonzero: Embree's primID is a quad, mapped back to
     * triangles by mb_scene_triangle_of) when at least half of its triangles pair up; else its
     * triangles, primID a triangle. */
    mb_quads quads;
    unsigned floor_geometry;  /* geomID of the floor, RTC_INVALID_GEOMETRY_ID if none */
    atomic_llong embree_bytes; /* memory Embree holds now (its memory monitor's running sum) */
    atomic_llong embree_peak_bytes;
    /* Embree reports errors through a callback (any thread); the first message is kept. */
    atomic_flag error_taken;
    char device_error[256];
    mb_throttle progress;
    int (*cancel)(void *user);
    void *cancel_user;
    atomic_int cancelled;     /* the build stopped because cancel said so */
} mb_scene;

/* The scene options a bake with opts uses (threads: its resolved thread count). */
void mb_scene_options_of_bake(const mb_bake_options *opts, int threads, mb_scene_options *so);

/* What mb_high_scene wraps: the scene and the options it was built for. */
struct mb_high_scene {
    mb_scene scene;
    mb_bake_options shape; /* the building bake's options (only those mb_bake_options_same_scene reads matter) */
    double seconds_build;  /* wall seconds of the BVH build */
};

/* Creates the device ("threads=N[,isa=...]") and the geometry of high (local frame). high must
 * have at least one triangle. On failure the scene is released and zeroed. */
mb_result mb_scene_create(mb_scene *s, const mb_mesh *high, const mb_scene_options *opts,
                          mb_error *err);

/* Commits the scene: the BVH build. Required once before any ray is traced. */
mb_result mb_scene_build(mb_scene *s, mb_error *err);

/* Releases the scene and device and zeroes *s. Safe on a zeroed scene. */
void mb_scene_free(mb_scene *s);

/* The vertex (index v) of the local float geometry, widened to double. */
static inline void mb_scene_vertex(const mb_scene *s, uint32_t v, double out[3])
{
    const float *p = s->vertices + 3 * (size_t)v;
    out[0] = p[0];
    out[1] = p[1];
    out[2] = p[2];
}

/* A world point in the local frame, rounded once to float. */
static inline void mb_scene_local_point(const mb_scene *s, const double world[3], float out[3])
{
    for (int c = 0; c < 3; ++c)
        out[c] = (float)((world[c] - s->centre[c]) / s->scale);
}

/* Embree's primitive prim of the high poly, hit at (u, v), as the mesh's triangle and its
 * barycentrics: the identity for a triangle scene. */
static inline uint32_t mb_scene_triangle_of(const mb_scene *s, uint32_t prim, float *u, float *v)
{
    if (!s->quads.count)
        return prim;
    uint32_t triangle;
    mb_quads_hit_triangle(&s->quads, s->mesh->indices, prim, *u, *v, &triangle, u, v);
    return triangle;
}

/* A world distance (or INFINITY) in local units, as Embree's tfar takes it. */
static inline float mb_scene_local_distance(const mb_scene *s, double world)
{
    return (float)(world / s->scale);
}

#endif
