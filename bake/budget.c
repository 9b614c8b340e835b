/* budget.c - a bake's memory, estimated before it is allocated (contract: budget.h). */
#define _DEFAULT_SOURCE
#include "bake/budget.h"
#include "bake/footprint.h"

#include "bake/pass.h"

#include <stdio.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>

uint64_t mb_budget_scene_bytes(const mb_mesh *high)
{
    const uint64_t nv = high->vertex_count, nt = high->triangle_count;
    return 12u * nv + 16u + (high->normals || high->face_normals ? 0u : 12u * nv) + (uint64_t)MB_BUDGET_BVH_BUILD_BYTES * nt;
}

uint64_t mb_budget_texture_bytes(int width, int height, int channels)
{
    const uint64_t level0 = (uint64_t)(width > 0 ? width : 0) * (uint64_t)(height > 0 ? height : 0) *
                            (uint64_t)(channels > 0 ? channels : 0) * 4u;
    return level0 + level0 / 3u;
}

uint64_t mb_budget_textures_bytes(uint64_t images, uint64_t largest)
{
    const uint64_t cached = (uint64_t)MB_TEXTURE_CACHE_MB * 1024u * 1024u + largest;
    return images ? MB_BUDGET_TEXTURE_SYSTEM_BYTES + (images < cached ? images : cached) : 0;
}

void mb_bake_estimate_memory(const mb_bake_stats *st, const mb_mesh *high, mb_memory_estimate *out)
{
    memset(out, 0, sizeof *out);
    int planes = 0;
    for (int s = 0; s < MB_SIG_COUNT; ++s)
        planes += (st->signals & MB_SIGNAL_BIT(s)) != 0;
    int scratch_planes = 0; /* the bent-normal planes not asked for, which the ao pass hands over in */
    for (int s = MB_SIG_BENT_NORMAL_X; (st->signals & mb_pass_bent_normal.writes) && s <= MB_SIG_BENT_NORMAL_Z; ++s)
        scratch_planes += !(st->signals & MB_SIGNAL_BIT(s));
    int flags[MB_MAX_PASSES], count;
    const uint32_t reads = mb_pass_select(st, flags);
    const mb_pass *const *table = mb_pass_table(&count);
    /* the planes, coverage and miss, and adaptive AO's rays and error planes */
    uint64_t per_texel = 4u * (uint64_t)(planes + scratch_planes) + 2u +
                         (st->ao_error > 0 && (st->signals & MB_SIGNAL_BIT(MB_SIG_AO)) ? 8u : 0u),
             kk = (uint64_t)st->supersample * (uint64_t)st->supersample;
    uint64_t per_thread_texel = kk * sizeof(mb_texel_sample);
    for (int i = 0; i < count; ++i)
        if (flags[i] && !(table[i]->provides & MB_INPUT_PROJECTION) &&
            !(mb_pass_inputs(table[i], st) & MB_INPUT_PROJECTION))
            per_texel += 1; /* its own validity plane */
    /* Padding: the validity mask, then frontier dilation's state byte and its frontier (lists of
     * texel indices that double as they grow, and the new values: taken as a quarter of the map),
     * or push-pull's pyramid (values and counts, 4/3 of the map). */
    if (st->padding != MB_PADDING_NONE && planes > 0)
        per_texel += st->padding == MB_PADDING_INFINITE ? 1u + (4u * (uint64_t)planes + 4u) * 4u / 3u
                                                        : 2u + (16u + 4u * (uint64_t)planes) / 4u;
    out->texels = per_texel * st->texels;
    const uint64_t tw = (uint64_t)(st->tile_size < st->width ? st->tile_size : st->width);
    const uint64_t th = (uint64_t)(st->tile_size < st->height ? st->tile_size : st->height);
    /* a tile's samples and a row of hits (an mb_surface_hit is under 64 bytes) */
    out->threads = (uint64_t)st->threads * (tw * th * per_thread_texel + tw * kk * 64u);
    if (reads & MB_INPUT_FOOTPRINT) {
        /* the footprint's: a tile's offsets and samples, a row of its hits */
        const uint64_t n = (uint64_t)st->footprint_samples;
        out->threads += (uint64_t)st->threads * (tw * th * n * (sizeof(mb_texel_sample) + 2 * sizeof(double)) +
                                                 tw * n * 65u);
        /* the default footprint's refinement: a row of refined texels' further positions, their
         * samples and hits (bake.c's worker), about 5 MB a thread at 64-texel tiles */
        mb_footprint f;
        mb_footprint_init(&f, 0, (uint32_t)n, !st->footprint_everywhere);
        const uint64_t e = f.refined - f.count;
        out->threads += (uint64_t)st->threads * (e * 2 * sizeof(double) + tw * e * (sizeof(mb_texel_sample) + 65u) +
                                                 tw * sizeof(uint32_t));
    }
    if (high && (reads & MB_INPUT_HIGH)) {
        out->scene = mb_budget_scene_bytes(high);
        if (st->signals & (MB_SIGNAL_BIT(MB_SIG_CURVATURE) | MB_SIGNAL_BIT(MB_SIG_CAVITY)))
            out->scene += 64u * (uint64_t)high->vertex_count; /* per-vertex normals, welding, cotangent sums and areas */
    }
    out->total = out->texels + out->threads + out->scene;
}

/* A "Key: N kB" field of a /proc file, in bytes; 0 if absent. */
static uint64_t proc_kb_field(const char *path, const char *key)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return 0;
    char line[256];
    size_t n = strlen(key);
    unsigned long long kb = 0;
    while (fgets(line, sizeof line, f))
        if (!strncmp(line, key, n) && line[n] == ':' && sscanf(line + n + 1, "%llu", &kb) == 1)
            break;
    fclose(f);
    return (uint64_t)kb * 1024u;
}

/* What is left under a resource limit once `used` bytes count against it. */
static uint64_t left_under(int resource, uint64_t used)
{
    struct rlimit lim;
    if (getrlimit(resource, &lim) != 0 || lim.rlim_cur == RLIM_INFINITY)
        return UINT64_MAX;
    return (uint64_t)lim.rlim_cur > used ? (uint64_t)lim.rlim_cur - used : 0;
}

uint64_t mb_memory_available(void)
{
    uint64_t avail = proc_kb_field("/proc/meminfo", "MemAvailable");
    if (!avail) {
        long pages = sysconf(_SC_AVPHYS_PAGES), page = sysconf(_SC_PAGESIZE);
        avail = pages > 0 && page > 0 ? (uint64_t)pages * (uint64_t)page : UINT64_MAX;
    }
    uint64_t as = left_under(RLIMIT_AS, proc_kb_field("/proc/self/status", "VmSize"));
    uint64_t data = left_under(RLIMIT_DATA, proc_kb_field("/proc/self/status", "VmData"));
    if (as < avail)
        avail = as;
    return data < avail ? data : avail;
}

mb_result mb_memory_check(const char *what, uint64_t needed, mb_error *err)
{
    const uint64_t avail = mb_memory_available();
    if (needed <= avail)
        return MB_OK;
    const double gib = 1024.0 * 1024.0 * 1024.0;
    return mb_error_set(err, MB_ERR_NOMEM, "%s needs about %.2f GiB, %.2f GiB available", what,
                        (double)needed / gib, (double)avail / gib);
}
