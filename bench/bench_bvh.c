/* bench_bvh.c - which BVH build the bake should use: build time, BVH bytes and build + trace time
 * for every Embree build quality, robust on and off, and compact leaves.
 *
 * On the sculpt fixture (default 2.1M high-poly triangles) each configuration's scene is built
 * (wall and CPU seconds, the bytes Embree holds after the build and at its peak during it), then
 * at each map size the bake's work is traced on it: the projection of every covered texel centre
 * (ao_paths.h, as mb_bake projects) and the AO rays of every hit, once through rtcOccluded1 per
 * ray and once through rtcOccluded1M streams of 16 texels' rays (the bake's own path). The total
 * is build + projection + AO. CPU seconds are the
 * figure to compare on a shared machine: wall seconds depend on what else runs.
 * Robust configurations must agree on the open count (they test the same triangles
 * watertight); the table marks the non-robust ones that differ from the default's.
 *
 * usage: bench_bvh [--triangles N] [--sizes N,N,...] [--samples N] [--threads N]
 * (defaults: 2100000 triangles, sizes 512,2048, 64 samples, all cores)
 */
#include "ao_paths.h"
#include "fixtures/fixtures.h"

#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct bvh_config {
    const char *name;
    unsigned flags;
} bvh_config;

static const bvh_config configs[] = {
    {"robust, MEDIUM (default: quads where the triangles pair up)", 0},
    {"robust, MEDIUM, triangles never paired", MB_SCENE_TRIANGLES},
    {"robust, LOW, triangles never paired", MB_SCENE_TRIANGLES | MB_SCENE_QUALITY_LOW},
    {"robust, LOW", MB_SCENE_QUALITY_LOW},
    {"robust, HIGH", MB_SCENE_QUALITY_HIGH},
    {"robust, compact, MEDIUM", MB_SCENE_COMPACT},
    {"robust, compact, LOW", MB_SCENE_COMPACT | MB_SCENE_QUALITY_LOW},
    {"not robust, LOW", MB_SCENE_NOT_ROBUST | MB_SCENE_QUALITY_LOW},
    {"not robust, MEDIUM", MB_SCENE_NOT_ROBUST | MB_SCENE_QUALITY_MEDIUM},
    {"not robust, HIGH", MB_SCENE_NOT_ROBUST | MB_SCENE_QUALITY_HIGH},
};
#define CONFIG_COUNT ((int)(sizeof configs / sizeof configs[0]))
#define MAX_SIZES 4

typedef struct size_run {
    double project_wall, project_cpu;
    double wall[2], cpu[2]; /* AO: [0] rtcOccluded1, [1] rtcOccluded1M of 16 texels' rays */
    uint64_t rays, open[2];
} size_run;

typedef struct config_run {
    double build_wall, build_cpu;
    long long bytes, peak_bytes;
    size_run sizes[MAX_SIZES];
} config_run;

int main(int argc, char **argv)
{
    long triangles = 2100000, samples = 64, threads = omp_get_num_procs();
    int sizes[MAX_SIZES] = {512, 2048}, size_count = 2;
    for (int i = 1; i + 1 < argc; i += 2) {
        if (!strcmp(argv[i], "--sizes")) {
            size_count = 0;
            for (char *p = argv[i + 1]; *p && size_count < MAX_SIZES;) {
                sizes[size_count++] = (int)strtol(p, &p, 10);
                p += *p == ',';
            }
            continue;
        }
        long *dst = !strcmp(argv[i], "--triangles") ? &triangles : !strcmp(argv[i], "--samples") ? &samples
                  : !strcmp(argv[i], "--threads") ? &threads : NULL;
        if (!dst) {
            fprintf(stderr, "usage: bench_bvh [--triangles N] [--sizes N,N,...] [--samples N] [--threads N]\n");
            return 2;
        }
        *dst = atol(argv[i + 1]);
    }
    for (int s = 0; s < size_count; ++s)
        if (sizes[s] < 1 || sizes[s] > 16384) {
            fprintf(stderr, "bench_bvh: size %d out of range (1..16384)\n", sizes[s]);
            return 2;
        }
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    if (mb_fixture_sculpt((size_t)triangles, &low, &high, &err) != MB_OK) {
        fprintf(stderr, "bench_bvh: %s\n", err.message);
        return 1;
    }
    /* The bake's default distances (bake.c): AO 10% of the high poly's diagonal, projection 5%
     * of the low poly's each way. */
    double lo[3], hi[3];
    const double high_diag = mb_mesh_bounds(&high, lo, hi), low_diag = mb_mesh_bounds(&low, lo, hi);
    printf("sculpt fixture: %zu high-poly triangles, %zu vertices; %ld samples, %ld threads\n", high.triangle_count,
           high.vertex_count, samples, threads);
    mb_sampler sampler;
    mb_sampler_init(&sampler, MB_SAMPLER_DEFAULT, 0); /* the bake's default */
    int path_count;
    const bench_path *paths = bench_paths(&path_count);
    const bench_path *trace_paths[2] = {&paths[0], &paths[bench_bake_path()]};

    config_run runs[CONFIG_COUNT];
    memset(runs, 0, sizeof runs);
    for (int c = 0; c < CONFIG_COUNT; ++c) {
        config_run *run = &runs[c];
        mb_scene scene;
        mb_scene_options so = {.threads = (int)threads, .bvh = configs[c].flags};
        double t0 = mb_seconds_now(), c0 = bench_cpu_seconds();
        if (mb_scene_create(&scene, &high, &so, &err) != MB_OK || mb_scene_build(&scene, &err) != MB_OK) {
            fprintf(stderr, "bench_bvh: %s: %s\n", configs[c].name, err.message);
            return 1;
        }
        run->build_wall = mb_seconds_now() - t0;
        run->build_cpu = bench_cpu_seconds() - c0;
        run->bytes = atomic_load(&scene.embree_bytes);
        run->peak_bytes = atomic_load(&scene.embree_peak_bytes);
        const float tfar = mb_scene_local_distance(&scene, 0.1 * high_diag);
        for (int s = 0; s < size_count; ++s) {
            size_run *sr = &run->sizes[s];
            bench_hits hits;
            t0 = mb_seconds_now(), c0 = bench_cpu_seconds();
            if (bench_collect_hits(&scene, &low, sizes[s], sizes[s], 64, 0.05 * low_diag, 0.05 * low_diag,
                                   (int)threads, &hits, &err) != MB_OK) {
                fprintf(stderr, "bench_bvh: %s\n", err.message);
                return 1;
            }
            sr->project_wall = mb_seconds_now() - t0;
            sr->project_cpu = bench_cpu_seconds() - c0;
            for (int p = 0; p < 2; ++p) {
                bench_trace_result r = bench_trace(trace_paths[p], &scene, &hits, &sampler, tfar, (uint32_t)samples,
                                                   (int)threads, NULL);
                if (!r.rays) {
                    fprintf(stderr, "bench_bvh: out of memory tracing\n");
                    return 1;
                }
                sr->wall[p] = r.wall, sr->cpu[p] = r.cpu, sr->rays = r.rays, sr->open[p] = r.open;
            }
            bench_hits_free(&hits);
            printf("%s at %d^2: build %.2f s, projection %.2f s, AO %.2f / %.2f CPU s (%llu rays)\n",
                   configs[c].name, sizes[s], run->build_cpu, sr->project_cpu, sr->cpu[0], sr->cpu[1],
                   (unsigned long long)sr->rays);
            fflush(stdout);
        }
        mb_scene_free(&scene);
    }

    /* The table: totals in CPU seconds (wall in parentheses). */
    printf("\n| BVH | build s | BVH B/tri | build peak B/tri |");
    for (int s = 0; s < size_count; ++s)
        printf(" %d^2 total, rtcOccluded1 | %d^2 total, 1M stream |", sizes[s], sizes[s]);
    printf("\n|---|---:|---:|---:|");
    for (int s = 0; s < size_count; ++s)
        printf("---:|---:|");
    printf("\n");
    int robust_disagree = 0;
    for (int c = 0; c < CONFIG_COUNT; ++c) {
        const config_run *run = &runs[c];
        printf("| %s | %.2f (%.2f) | %.1f | %.1f |", configs[c].name, run->build_cpu, run->build_wall,
               (double)run->bytes / (double)high.triangle_count, (double)run->peak_bytes / (double)high.triangle_count);
        for (int s = 0; s < size_count; ++s) {
            const size_run *sr = &run->sizes[s];
            int differs = sr->open[0] != runs[0].sizes[s].open[0] || sr->open[1] != sr->open[0];
            if (differs && !(configs[c].flags & MB_SCENE_NOT_ROBUST))
                robust_disagree = 1;
            for (int p = 0; p < 2; ++p)
                printf(" %.2f (%.2f)%s |", run->build_cpu + sr->project_cpu + sr->cpu[p],
                       run->build_wall + sr->project_wall + sr->wall[p], differs && p == 1 ? " *" : "");
        }
        printf("\n");
    }
    printf("\nseconds: CPU (wall); total = build + projection + AO; * = open count differs from the default's\n");
    for (int s = 0; s < size_count; ++s)
        printf("%d^2: %llu AO rays, open %llu (default BVH)\n", sizes[s], (unsigned long long)runs[0].sizes[s].rays,
               (unsigned long long)runs[0].sizes[s].open[0]);
    if (robust_disagree)
        printf("MISMATCH: robust configurations disagree on the open count\n");
    mb_mesh_free(&low);
    mb_mesh_free(&high);
    return robust_disagree ? 1 : 0;
}
