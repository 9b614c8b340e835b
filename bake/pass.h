/* pass.h - the pass table: what each bake pass reads, which signals it writes, and the hooks the
 * tile loop calls (internal to bake/).
 *
 * A pass is one `const mb_pass` in its own file (bake/pass_<name>.c) plus one line of
 * MB_PASS_TABLE below. The plan (plan.c) walks from the requested signals back through the
 * table: the pass that writes a signal runs, and so does every pass that provides an input it
 * reads. Nothing else runs, so what a bake costs follows from the table's data alone.
 *
 * How the tile loop (bake.c) drives a pass, per thread, for each tile:
 *   tile_begin (optional) once, then for each texel of the tile, row by row:
 *   begin; accumulate once per covered sample position (for a pass that reads the projection,
 *   only those whose projection hit); end, which writes the texel into the requested planes;
 *   after each row's texels, row_end (optional), where a pass that deferred its texels' work
 *   (the ao pass traces a row's rays as streams) finishes them and writes them.
 * The projection itself is the table's first entry: the loop projects each covered sample
 * position once and hands the hit to every pass that reads it. The footprint (footprint.h) is
 * the second: a pass whose inputs hold MB_INPUT_FOOTPRINT instead of the projection gets
 * accumulate once per footprint position whose projection hit, which is how a signal that
 * averages over the texel reads the texel's area rather than K x K points of it
 * (normal-variance always; the normal, curvature, colours, materials, object normals, positions
 * and height when the bake asks for a footprint count, mb_pass_averaging_inputs). At the
 * default count the footprint refines: before a row's texels run, each footprint reader with a
 * refine hook takes a first look at every texel (begin, accumulate over its first positions,
 * refine), and a texel one of them finds unsure gets its further positions projected, which
 * every footprint reader then accumulates after the first ones. A pass's inputs hold one of
 * the two, never both; its `reads` lists every input it may need. A pass with shading_normal gets each hit's
 * shading normal with the high poly's normal map applied (normal_map.c), computed by the loop
 * for it, so every pass that reads the shading normal reads the same perturbed one.
 *
 * Determinism: a hook may depend only on the texel, its samples and the bake's inputs, never on
 * the tile size, the thread or the order of texels.
 */
#ifndef MB_BAKE_PASS_H
#define MB_BAKE_PASS_H

#include "maskbake.h"

#include <stdatomic.h>

#include "bake/ao.h"
#include "bake/footprint.h"
#include "bake/project.h"
#include "bake/raster.h"
#include "bake/sampler.h"

/* The largest supersampling factor K (K x K sub-positions per texel). */
#define MB_MAX_SUPERSAMPLE 16

/* Inputs a pass reads (mb_pass.reads) or provides to others (mb_pass.provides). */
enum {
    MB_INPUT_HIGH = 1u << 0,       /* the high poly (a scene is built) */
    MB_INPUT_PROJECTION = 1u << 1, /* each sample position's hit on the high poly */
    MB_INPUT_LOW = 1u << 2,        /* the low poly's own attributes (materials, tangent frames) */
    MB_INPUT_AO_BENT = 1u << 3,    /* each texel's mean open AO direction, left by the ao pass in the
                                      bent-normal planes before the row's later passes run */
    MB_INPUT_FOOTPRINT = 1u << 4   /* each texel's footprint positions' hits (bake/footprint.h) */
};
#define MB_INPUT_COUNT 5

/* The high poly's texture system during a bake: the caller's (opts->textures), or the one the
 * first pass that reads textures opens and every later one shares (mb_material_textures_open:
 * prepare hooks run one at a time); mb_bake frees `owned` and `decoded` after the passes'
 * release. decoded[file - 1] holds a bit per decoding (mb_hit_textures_reserve) of the images
 * the passes will read, bytes the sum of their mb_budget_texture_bytes. */
typedef struct mb_bake_textures {
    const mb_texture_system *system;
    mb_texture_system *owned;
    uint8_t *decoded;
    uint64_t bytes;
} mb_bake_textures;

/* Everything the passes share during a bake; read-only while tiles run. */
typedef struct mb_bake_setup {
    const mb_mesh *low, *high;     /* high is NULL when no planned pass reads it */
    const mb_bake_options *opts;   /* as given */
    const mb_bake_stats *resolved; /* sizes, samples, supersample, distances (defaults filled in) */
    const mb_raster_bins *bins;
    const mb_projector *projector; /* scene NULL when nothing reads the high poly */
    const mb_footprint *footprint; /* the texel footprint's positions (resolved count) */
    const mb_ao_tracer *tracer;
    mb_bake_textures *textures;    /* never NULL; written only by prepare hooks */
    mb_signal_set signals;         /* the requested signals: planes[s] is non-NULL exactly for them */
    float *planes[MB_SIG_COUNT];
    /* While the denoiser runs, the variance of the estimate of each denoised signal weighed by its
     * own (MB_DENOISE_BY_OWN) per texel; else NULL. */
    float *variance[MB_SIG_COUNT];
    /* Adaptive AO only (else NULL): rays traced and 95% half-width reached per texel, written by
     * the ao pass for every texel it ends (0 without a hit) and never padded. */
    float *ao_rays, *ao_error;
} mb_bake_setup;

/* One pass running on one thread. */
typedef struct mb_pass_run {
    const mb_bake_setup *setup;
    const void *data;              /* what the pass's prepare made, or NULL */
    void *state;                   /* state_size bytes: the current texel's */
    void *scratch;                 /* scratch_size bytes: the current tile's */
    uint64_t rays;                 /* rays this pass traced on this thread; hooks add to it */
    mb_projection_tally projections; /* a pass's own projections (mb_project_sample_tallied) */
} mb_pass_run;

typedef struct mb_pass_texel {
    size_t index;                  /* y * width + x: the planes' index, the random streams' key */
    int x, y;                      /* texel coordinates */
    int tx, ty;                    /* position within the tile */
} mb_pass_texel;

typedef struct mb_pass_sample {
    uint32_t sub;                  /* sub-position index s = b * K + a (raster.h), or for a pass
                                      that reads the footprint, the footprint position's index */
    const mb_texel_sample *low;    /* the low-poly triangle and barycentrics there */
    const mb_surface_hit *hit;     /* the projection's hit, or NULL for a pass that does not read it */
    /* For a pass with shading_normal: the hit's shading normal as the high poly's normal map
     * perturbs it (mb_normal_map_apply), else NULL: [0..3) the unit direction, [3] the length of
     * the mean of the normals it stands for. hit->shading_normal and exactly 1 where the hit's
     * material has no normal map; below 1 where the map's normals spread under the position's
     * footprint. */
    const double *normal;
} mb_pass_sample;

typedef struct mb_pass_tile {
    int index;                     /* tile number (mb_raster_tile numbering) */
    int x0, y0, w, h;              /* its rectangle in texels */
} mb_pass_tile;

/* What the plan knows when it estimates rays: covered sample positions, per sub-position index. */
typedef struct mb_pass_estimate {
    const mb_bake_stats *resolved;
    const mb_bake_options *opts;
    const uint64_t *covered_by_sub;  /* K*K counts: texels whose sub-position j is covered */
    const mb_mesh *low;              /* or NULL: then every position counts as covered */
} mb_pass_estimate;

/* Covered sample positions of the whole map at k x k sub-positions per texel (rasterized when
 * e->low is given, else every position). */
uint64_t mb_pass_estimate_covered(const mb_pass_estimate *e, int k);

/* Covered footprint positions of the whole map (rasterized when e->low is given, else every
 * position of every texel). */
uint64_t mb_pass_estimate_footprint(const mb_pass_estimate *e);

/* What weighs the denoiser's filter of a pass's denoised signals (mb_pass.denoise_weights). */
enum {
    MB_DENOISE_BY_AO = 0,  /* AO's values and binomial variance: the AO itself, and the signals its
                              rays estimate (the bent normal); filtered only when AO is baked */
    MB_DENOISE_BY_OWN = 1  /* each signal's own values and the variance of its estimate, which the
                              pass's end writes (mb_pass_put_variance): a signal whose features
                              AO and the hits' guides do not see (thickness behind a flat face) */
};

/* Where a pass's own rays are counted (mb_bake_stats). */
enum { MB_RAYS_PROJECTION = 0, MB_RAYS_AO, MB_RAYS_THICKNESS };

typedef struct mb_pass {
    const char *name;
    uint32_t reads;                /* MB_INPUT_* it may need */
    /* Optional: the inputs it needs for these resolved options (a subset of reads); reads
     * without it. */
    uint32_t (*inputs)(const mb_bake_stats *resolved);
    uint32_t provides;             /* MB_INPUT_* it produces for other passes */
    int traces_rays;               /* casts rays (its own, or the projection's) */
    int rays_tally;                /* which stats count its rays: MB_RAYS_* */
    mb_signal_set writes;          /* MB_SIGNAL_BIT of every signal it can write */
    mb_signal_set denoised;        /* of those, the ones estimated by rays that --denoise filters
                                      (bake/denoise.h); AO first: its variance weighs the filter */
    int denoised_unit_vector;      /* its denoised signals are the three components (X, Y, Z, stored
                                      v * 0.5 + 0.5) of a unit vector, renormalised after the filter */
    int denoise_weights;           /* what weighs the filter of its denoised signals: MB_DENOISE_BY_* */
    int shading_normal;            /* reads mb_pass_sample.normal: the tile loop applies the high
                                      poly's normal map at each hit it hands the pass */
    int reads_textures;            /* samples the high poly's material textures at its hits (the
                                      high poly is loaded with their UV sets); a pass with
                                      shading_normal reads its normal map (and normal-variance the
                                      base's roughness texture) without saying so here */
    size_t state_size;             /* bytes of per-texel state */
    /* Optional. Bytes of per-tile scratch for tiles up to tile_w x tile_h. */
    size_t (*scratch_size)(const mb_bake_setup *setup, int tile_w, int tile_h);
    /* Optional. Once per bake before the tiles: per-mesh work (curvature, tangent frames) and
     * input checks (a vertex-color bake of a high poly without colours is MB_ERR_INPUT). */
    mb_result (*prepare)(const mb_bake_setup *setup, void **data, mb_error *err);
    void (*release)(void *data);
    void (*tile_begin)(mb_pass_run *run, const mb_pass_tile *tile);                   /* optional */
    void (*begin)(mb_pass_run *run, const mb_pass_texel *texel);
    void (*accumulate)(mb_pass_run *run, const mb_pass_texel *texel, const mb_pass_sample *s);
    /* Writes the texel into setup->planes (those that are non-NULL); returns 1 when the value
     * came from samples, 0 when the texel got the neutral value. */
    int (*end)(mb_pass_run *run, const mb_pass_texel *texel);
    /* Optional. After the last texel of each tile row: writes the texels whose end deferred
     * their value (end's return must not depend on it). The samples' hits of the row are still
     * valid here. */
    void (*row_end)(mb_pass_run *run);
    uint64_t (*estimate_rays)(const mb_pass_estimate *e); /* optional: 0 rays without it */
    /* Optional. Once after every tile, before padding: whole-map work (height's own range) and
     * what the pass records in the bake's stats (its ranges, its region count). */
    mb_result (*finish)(const mb_bake_setup *setup, void *data, const uint8_t *coverage, const uint8_t *miss,
                        mb_bake_stats *stats, mb_error *err);
    /* Optional, for a pass that reads the footprint: after begin and the accumulate of a
     * texel's first footprint positions (a first look, whose state is then discarded), returns
     * nonzero when they leave the texel's value unsure, and the texel takes the footprint's
     * refined positions (footprint.h) for every pass that reads it. Only the default footprint
     * refines. Returns the positions the texel should take in all (footprint->count ..
     * footprint->refined; 0 or count: no more); the texel takes the most any reader asks. */
    uint32_t (*refine)(mb_pass_run *run, const mb_pass_texel *texel);
} mb_pass;

/* The pass table, in dependency order: a pass that provides an input comes before the passes
 * that read it. */
#define MB_PASS_TABLE(X) \
    X(projection)        \
    X(footprint)         \
    X(ao)                \
    X(normal)            \
    X(normal_variance)   \
    X(curvature)         \
    X(vertex_color)      \
    X(material)          \
    X(low_material)      \
    X(bent_normal)       \
    X(thickness)         \
    X(height)            \
    X(object_normal)     \
    X(position)          \
    X(id)

#define MB_PASS_DECLARE(name) extern const mb_pass mb_pass_##name;
MB_PASS_TABLE(MB_PASS_DECLARE)
#undef MB_PASS_DECLARE

/* The table: *count entries in dependency order. */
const mb_pass *const *mb_pass_table(int *count);

/* The inputs of a pass that averages a quantity over the texel (normal, curvature, vertex
 * colours, materials, object normals, positions, height): `reads` with the projection's K x K positions, or with the footprint's
 * instead when the bake asked for a footprint count (mb_bake_stats.footprint_everywhere). */
uint32_t mb_pass_averaging_inputs(uint32_t reads, const mb_bake_stats *resolved);

/* mb_pass_averaging_inputs of a pass that reads the high poly at its hits and nothing else: the
 * `inputs` hook of curvature, vertex colours, materials, object normals, positions and height. */
uint32_t mb_pass_averaging_high_inputs(const mb_bake_stats *resolved);

/* The inputs pass p needs under the resolved options. */
static inline uint32_t mb_pass_inputs(const mb_pass *p, const mb_bake_stats *resolved)
{
    return p->inputs ? p->inputs(resolved) : p->reads;
}

/* The passes that bake resolved->signals: flags[i] is 1 for table entry i when it runs.
 * Returns the MB_INPUT_* set the planned passes read. */
uint32_t mb_pass_select(const mb_bake_stats *resolved, int flags[MB_MAX_PASSES]);

/* The requested signal set of opts (AO when !signals_given); MB_ERR_USAGE for unknown bits. */
mb_result mb_pass_requested_signals(const mb_bake_options *opts, mb_signal_set *signals, mb_error *err);

/* AO rays of sub-position j of n for `samples` per texel: an even share, the remainder to the
 * first ones, at least 1 (bake.c's supersampling rule). */
static inline uint32_t mb_rays_of_sub(uint32_t samples, uint32_t n, uint32_t j)
{
    uint32_t r = samples / n + (j < samples % n);
    return r ? r : 1;
}

/* The first ray index of each of the kk sub-positions into first[kk] for `samples` per texel
 * (mb_rays_of_sub); returns the rays a texel traces in all. */
static inline uint32_t mb_rays_first_of_subs(uint32_t samples, uint32_t kk, uint32_t *first)
{
    uint32_t total = 0;
    for (uint32_t j = 0; j < kk; ++j) {
        first[j] = total;
        total += mb_rays_of_sub(samples, kk, j);
    }
    return total;
}

/* Rays of a pass that spreads `samples` rays per texel over its sub-positions as AO does
 * (mb_rays_of_sub), for every covered sub-position (as if every one hit). */
static inline uint64_t mb_pass_estimate_spread(const mb_pass_estimate *e)
{
    const uint32_t kk = (uint32_t)(e->resolved->supersample * e->resolved->supersample);
    uint64_t rays = 0;
    for (uint32_t j = 0; j < kk; ++j)
        rays += e->covered_by_sub[j] * mb_rays_of_sub((uint32_t)e->resolved->samples, kk, j);
    return rays;
}

/* The world position of a hit (scene frame to world), in double. */
static inline void mb_hit_world_position(const mb_scene *scene, const mb_surface_hit *hit, double out[3])
{
    for (int c = 0; c < 3; ++c)
        out[c] = (double)hit->position[c] * scene->scale + scene->centre[c];
}

/* Writes v into plane s when that plane was requested. */
static inline void mb_pass_put(const mb_bake_setup *setup, mb_signal s, size_t texel, float v)
{
    if (setup->planes[s])
        setup->planes[s][texel] = v;
}

/* Writes the variance of signal s's estimate at texel when the denoiser reads it. */
static inline void mb_pass_put_variance(const mb_bake_setup *setup, mb_signal s, size_t texel, float v)
{
    if (setup->variance[s])
        setup->variance[s][texel] = v;
}

/* Per-texel means of up to 8 values: the state of the passes that average their samples. */
typedef struct mb_pass_mean {
    double sum[8];
    uint32_t count;
} mb_pass_mean;

/* begin hook of a pass whose state is an mb_pass_mean. */
void mb_pass_mean_begin(mb_pass_run *run, const mb_pass_texel *texel);

/* Adds one sample of n values to the mean in run->state. */
static inline void mb_pass_mean_add(mb_pass_run *run, const double *values, int n)
{
    mb_pass_mean *m = run->state;
    for (int i = 0; i < n; ++i)
        m->sum[i] += values[i];
    m->count++;
}

/* Writes the mean of value i into signals[i]'s plane (the neutral value without samples);
 * returns 1 when there were samples. */
int mb_pass_mean_end(const mb_pass_run *run, const mb_pass_texel *texel, const mb_signal *signals, int n);

/* The barycentric weights of a hit's corners 0, 1, 2 (Embree's u, v are corners 1 and 2). */
static inline void mb_hit_weights(const mb_surface_hit *hit, double w[3])
{
    w[1] = hit->u;
    w[2] = hit->v;
    w[0] = 1.0 - w[1] - w[2];
}

/* The high poly's textures as a pass reads them at its hits (hit_texture.c). */
typedef struct mb_hit_textures {
    const mb_texture_system *system; /* the bake's (setup->textures) */
    _Atomic uint64_t failed;         /* lookups whose image could not be read */
    _Atomic int failed_file;         /* the texture file of one of them (1-based) */
} mb_hit_textures;

/* The bake's texture system into out (the caller's, or one opened now and shared by every later
 * caller: call from prepare hooks, which run one at a time); its MB_ERR_INPUT. */
mb_result mb_hit_textures_open(const mb_bake_setup *setup, mb_hit_textures *out, mb_error *err);

/* The value of ref's channels [channel, channel + n) at the hit, filtered over the footprint of
 * one of the texel's sample positions (position_side: 1 / sqrt(positions a texel)) carried onto
 * the texture, into out[0 .. n); a failed lookup (zeros) is tallied in t. Thread-safe. */
void mb_hit_texture_value(const mb_bake_setup *setup, mb_hit_textures *t, double position_side,
                          const mb_texel_sample *low, const mb_surface_hit *hit, const mb_texture_ref *ref, int n,
                          float *out);

/* Counts the image ref reads (each file and decoding once a bake: as stored, sRGB-decoded or as
 * unit vectors) into the bake's texture memory (mb_budget_textures_bytes of the images' header
 * sizes), before any pixel is decoded; call from prepare hooks after mb_hit_textures_open.
 * MB_ERR_NOMEM naming the largest image counted when that exceeds the memory left. */
mb_result mb_hit_textures_reserve(const mb_bake_setup *setup, const mb_texture_ref *ref, mb_error *err);

/* MB_ERR_INPUT naming a texture whose image could not be read during the bake; MB_OK on NULL. */
mb_result mb_hit_textures_finish(const mb_bake_setup *setup, mb_hit_textures *t, mb_error *err);

/* The high poly's normal maps (normal_map.c): what the tile loop applies at each hit of a pass
 * with shading_normal. */
typedef struct mb_normal_map mb_normal_map;

/* Opens the normal maps of the high poly's materials and the MikkTSpace frames of their UV sets
 * on the high poly; *out is NULL when no material has one (the shading normals are read as
 * they are). MB_ERR_USAGE when the high poly lacks a map's UV set; a texture system's
 * MB_ERR_INPUT. Call once, before the tiles. */
mb_result mb_normal_map_open(const mb_bake_setup *setup, mb_normal_map **out, mb_error *err);

/* The shading normal at the hit with the normal map of its material applied, into n[4] (see
 * mb_pass_sample.normal), the map filtered over one of position_side's footprints (as
 * mb_hit_texture_value). nm NULL or a material without a map: the hit's own shading normal. */
void mb_normal_map_apply(mb_normal_map *nm, const mb_bake_setup *setup, double position_side,
                         const mb_texel_sample *low, const mb_surface_hit *hit, double n[4]);

/* mb_hit_textures_finish of the maps; MB_OK on NULL. */
mb_result mb_normal_map_finish(const mb_bake_setup *setup, mb_normal_map *nm, mb_error *err);

void mb_normal_map_free(mb_normal_map *nm);

/* MB_ERR_INPUT "<what>: no materials, which <pass> needs" unless mesh has materials
 * (pass_material.c). */
mb_result mb_pass_check_materials(const mb_mesh *mesh, const char *what, const char *pass, mb_error *err);

/* The high poly's material textures as a pass reads them (pass_material.c): factor x texture
 * at each hit, each lookup filtered over its sample position's footprint. */
typedef struct mb_material_textures mb_material_textures;
enum {
    MB_MATERIAL_READS_METALLIC = 1,
    MB_MATERIAL_READS_ROUGHNESS = 2,
    MB_MATERIAL_READS_BASE_COLOR = 4,
    MB_MATERIAL_READS_OCCLUSION = 8
};

/* Opens the textures of the high poly's materials that `reads` names, for a pass reading
 * `positions` sample positions a texel (mb_pass_sample_positions): opts->textures, or a
 * texture system of its own. *out is NULL when no material has such a texture (factors alone).
 * MB_ERR_USAGE when the high poly lacks a texture's UV set; a texture system's MB_ERR_INPUT. */
mb_result mb_material_textures_open(const mb_bake_setup *setup, unsigned reads, uint32_t positions,
                                    mb_material_textures **out, mb_error *err);

/* Releases what mb_material_textures_open made (a pass's release hook); safe on NULL. */
void mb_material_textures_close(void *textures);

/* A pass's finish hook over its mb_material_textures (or NULL): MB_ERR_INPUT naming a texture
 * whose image could not be read during the bake. */
mb_result mb_material_textures_finish(const mb_bake_setup *setup, void *textures, const uint8_t *coverage,
                                      const uint8_t *miss, mb_bake_stats *stats, mb_error *err);

/* The material at the sample's hit, v = metallic, roughness, base colour r, g, b: the hit
 * triangle's factors times what textures (may be NULL) reads of its textures there. */
void mb_material_values(mb_pass_run *run, const mb_material_textures *textures, const mb_pass_sample *sample,
                        double v[5]);

/* The sample positions a texel of pass p reads under setup: the footprint's count, or K x K. */
uint32_t mb_pass_sample_positions(const mb_pass *pass, const mb_bake_setup *setup);

/* The material of triangle t, or NULL when the mesh has none. */
static inline const mb_material *mb_triangle_material(const mb_mesh *m, uint32_t t)
{
    return m->materials && m->triangle_materials && m->material_count ? &m->materials[m->triangle_materials[t]]
                                                                      : NULL;
}

/* The low poly's MikkTSpace corner frames (bake/tangent_space.c), made by a pass's prepare. */
typedef struct mb_tangent_frames {
    float *corner_normals;  /* 9 * low triangles */
    float *corner_tangents; /* 12 * low triangles */
} mb_tangent_frames;

/* The frames of low (mb_mesh_corner_frames) into *out, freed with mb_tangent_frames_free (a
 * pass's release). */
mb_result mb_tangent_frames_make(const mb_mesh *low, mb_tangent_frames **out, mb_error *err);
void mb_tangent_frames_free(void *frames);

/* The unit tangent-space vector m that a MikkTSpace shader decodes to the direction of `world`
 * at barycentrics bary of low triangle `triangle`; (0, 0, 1) where the frame is degenerate. */
void mb_tangent_space_vector(const mb_tangent_frames *f, uint32_t triangle, const float bary[3],
                             const double world[3], double m[3]);

/* Writes the normalised sum (fallback when count is 0 or the sum is zero), Y negated when flip_y,
 * remapped v * 0.5 + 0.5, into signals[0..3)'s planes; returns count > 0. */
int mb_pass_put_unit_vector(const mb_pass_run *run, const mb_pass_texel *texel, const double sum[3], uint32_t count,
                            const mb_signal signals[3], const double fallback[3], int flip_y);

#endif
