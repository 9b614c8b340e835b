/* bench_ao.c - how close mb_bake's AO throughput comes to Embree's fastest query path, and its memory.
 *
 * 1. Builds the sculpt fixture (>= 2M high-poly triangles; a displaced sphere if the fixture is
 *    unavailable) and bakes AO through mb_bake: AO rays / bake seconds (the bake's time includes
 *    rasterization, projection and bookkeeping: that is the overhead measured).
 * 2. On the same mesh, the same Embree scene setup and thread count, traces the same rays through
 *    each of Embree's query paths (ao_paths.h): rtcOccluded1 per ray, rtcOccluded4/8/16 packets
 *    of a texel's rays, rtcOccluded1M streams of 1, 16 (the bake's own 1,024-ray streams at 64
 *    samples, bake/ao.c) or 64 texels (in texel order or sorted by direction octant, coherent or
 *    incoherent context) and rtcOccludedNM streams of 16-wide packets: the bake's own hit points
 *    (projected beforehand as the bake projects, timed apart), the same cosine directions from
 *    the same counter-based stream, the same tfar, in tile order.
 * Prints a Markdown table of Mrays/s per core (rays / CPU seconds) and wall for each path and the
 * bake, the ratio bake / best path (target >= 0.9), the same ratio with the projection (timed
 * alone: the paths start from its hits) added to the path, and exits 1 unless every path's open count
 * equals the bake's and every texel's AO is bit for bit the open fraction of its rtcOccluded1 rays. Then the memory: peak RSS of the bake against the target 150 bytes per
 * high-poly triangle + 16 per texel.
 *
 * usage: bench_ao [--triangles N] [--size N] [--samples N] [--threads N] [--tile-size N] [--repeat N]
 *                 [--ao-distance D|inf] [--fixture sculpt|well]
 * (defaults: 2100000 triangles, 512, 64 samples, all cores, the bake's default tile, 2 repeats,
 * the bake's default AO distance: 10% of the high poly's diagonal; --fixture well bakes the
 * cylindrical well, where about half the rays are occluded, to compare the paths' open counts)
 */
#define _XOPEN_SOURCE 700
#include "ao_paths.h"
#include "fixtures/fixtures.h"

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* VmHWM / VmRSS of this process from /proc (bytes), 0 if unknown. */
static uint64_t proc_status_bytes(const char *key)
{
    FILE *f = fopen("/proc/self/status", "r");
    if (!f)
        return 0;
    char line[256];
    uint64_t v = 0;
    size_t n = strlen(key);
    while (fgets(line, sizeof line, f))
        if (!strncmp(line, key, n) && line[n] == ':') {
            v = (uint64_t)strtoull(line + n + 1, NULL, 10) * 1024u;
            break;
        }
    fclose(f);
    return v;
}

/* Resets the peak-RSS mark (Linux >= 4.0), so the bake's peak is not the fixture builder's. */
static int reset_peak_rss(void)
{
    FILE *f = fopen("/proc/self/clear_refs", "w");
    if (!f)
        return 0;
    int ok = fputs("5", f) >= 0;
    return fclose(f) == 0 && ok;
}

/* The 1-minute load average as text ("?" if unknown): the machine is shared. */
static const char *load_average(void)
{
    static char text[32];
    FILE *f = fopen("/proc/loadavg", "r");
    if (!f || !fgets(text, sizeof text, f))
        snprintf(text, sizeof text, "?");
    if (f)
        fclose(f);
    char *space = strchr(text, ' ');
    if (space)
        *space = 0;
    return text;
}

static double hash_noise(double x, double y, double z)
{
    /* Sum of a few sines: smooth, cheap, bumpy enough to occlude itself. */
    return 0.5 * sin(7 * x + 3 * y) * cos(5 * z - 2 * x) + 0.25 * sin(17 * y + 11 * z) +
           0.125 * sin(31 * x - 23 * z + 13 * y);
}

/* Fallback pair: low = 24 x 48 lat-long UV sphere, high = a displaced sphere of ~triangles. */
static mb_result displaced_spheres(size_t triangles, mb_mesh *low, mb_mesh *high, mb_error *err)
{
    for (int pass = 0; pass < 2; ++pass) {
        mb_mesh *m = pass ? high : low;
        int rows = pass ? (int)sqrt((double)triangles / 4.0) : 24, cols = 2 * rows;
        size_t nv = (size_t)(rows + 1) * (size_t)(cols + 1), nt = (size_t)rows * (size_t)cols * 2;
        mb_result r = mb_mesh_alloc(m, nv, nt, 0, 0, pass == 0, err);
        if (r != MB_OK)
            return r;
        for (int i = 0; i <= rows; ++i)
            for (int j = 0; j <= cols; ++j) {
                double th = M_PI * i / rows, ph = 2 * M_PI * j / cols;
                double x = sin(th) * cos(ph), y = cos(th), z = sin(th) * sin(ph);
                double rad = pass ? 1.0 + 0.08 * hash_noise(x, y, z) : 1.0;
                double *p = m->positions + 3 * ((size_t)i * (cols + 1) + j);
                p[0] = rad * x, p[1] = rad * y, p[2] = rad * z;
            }
        size_t t = 0;
        for (int i = 0; i < rows; ++i)
            for (int j = 0; j < cols; ++j) {
                uint32_t a = (uint32_t)(i * (cols + 1) + j), b = a + 1, c = a + (uint32_t)cols + 1, d = c + 1;
                const uint32_t tri[2][3] = {{a, b, c}, {b, d, c}};
                for (int k = 0; k < 2; ++k, ++t) {
                    memcpy(m->indices + 3 * t, tri[k], sizeof tri[k]);
                    if (m->uvs)
                        for (int q = 0; q < 3; ++q) {
                            uint32_t v = tri[k][q];
                            m->uvs[6 * t + 2 * q] = (float)(v % (uint32_t)(cols + 1)) / cols;
                            m->uvs[6 * t + 2 * q + 1] = (float)(v / (uint32_t)(cols + 1)) / rows;
                        }
                }
            }
    }
    return MB_OK;
}

/* CPU time of the bake stage alone, taken from mb_bake's own progress calls (its first and last
 * "bake" report), so the scene build is not counted. */
typedef struct stage_clock { double cpu_start, cpu_end; } stage_clock;

static void on_progress(void *user, const char *stage, double fraction, double elapsed)
{
    (void)elapsed;
    stage_clock *c = user;
    if (strcmp(stage, "bake"))
        return;
    if (fraction == 0 && c->cpu_start == 0)
        c->cpu_start = bench_cpu_seconds();
    if (fraction == 1)
        c->cpu_end = bench_cpu_seconds();
}

/* The best (least) seconds of the runs of one path. */
typedef struct path_best { double wall, cpu; uint64_t rays, open; int unequal; } path_best;

static void best_of(path_best *b, const bench_trace_result *r, int first)
{
    if (first) {
        b->wall = r->wall, b->cpu = r->cpu, b->rays = r->rays, b->open = r->open, b->unequal = 0;
        return;
    }
    b->wall = fmin(b->wall, r->wall);
    b->cpu = fmin(b->cpu, r->cpu);
    b->unequal += r->open != b->open || r->rays != b->rays;
}

int main(int argc, char **argv)
{
    long triangles = 2100000, size = 512, samples = 64, threads = omp_get_num_procs(), tile = 0, repeat = 2;
    double ao_distance = 0;
    const char *fixture = "sculpt";
    for (int i = 1; i + 1 < argc; i += 2) {
        if (!strcmp(argv[i], "--fixture")) {
            fixture = argv[i + 1];
            continue;
        }
        if (!strcmp(argv[i], "--ao-distance")) {
            ao_distance = !strcmp(argv[i + 1], "inf") ? INFINITY : atof(argv[i + 1]);
            continue;
        }
        long *dst = !strcmp(argv[i], "--triangles") ? &triangles : !strcmp(argv[i], "--size") ? &size
                  : !strcmp(argv[i], "--samples") ? &samples : !strcmp(argv[i], "--threads") ? &threads
                  : !strcmp(argv[i], "--tile-size") ? &tile : !strcmp(argv[i], "--repeat") ? &repeat : NULL;
        if (!dst) {
            fprintf(stderr, "usage: bench_ao [--triangles N] [--size N] [--samples N] [--threads N] [--tile-size N] "
                            "[--repeat N] [--ao-distance D|inf] [--fixture sculpt|well]\n");
            return 2;
        }
        *dst = atol(argv[i + 1]);
    }
    if (repeat < 1)
        repeat = 1;
    /* The process's own footprint (code of Embree, OIIO, OpenMesh...) is not bake data. */
    uint64_t rss_start = proc_status_bytes("VmRSS");
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    double t0 = mb_seconds_now();
    const char *source = "mb_fixture_sculpt";
    if (!strcmp(fixture, "well")) {
        /* half of every ray occluded: the open counts of the paths are compared where it is hard */
        source = "mb_fixture_well (r = h = 1, 1024 segments)";
        if (mb_fixture_well(1.0, 1.0, 1024, &low, &high, &err) != MB_OK) {
            fprintf(stderr, "bench_ao: %s\n", err.message);
            return 1;
        }
    } else if (mb_fixture_sculpt((size_t)triangles, &low, &high, &err) != MB_OK) {
        fprintf(stderr, "bench_ao: sculpt fixture unavailable (%s); using a displaced sphere\n", err.message);
        mb_mesh_free(&low);
        mb_mesh_free(&high);
        source = "displaced sphere";
        if (displaced_spheres((size_t)triangles, &low, &high, &err) != MB_OK) {
            fprintf(stderr, "bench_ao: %s\n", err.message);
            return 1;
        }
    }
    printf("mesh: %s, high %zu triangles / %zu vertices, low %zu triangles (%.1f s to build)\n", source,
           high.triangle_count, high.vertex_count, low.triangle_count, mb_seconds_now() - t0);
    printf("machine: %d cores, load average %s\n", omp_get_num_procs(), load_average());

    /* ---- 1. the product: mb_bake */
    int have_reset = reset_peak_rss();
    uint64_t rss_before = proc_status_bytes("VmRSS");
    mb_bake_options o;
    memset(&o, 0, sizeof o);
    o.width = o.height = (int)size;
    o.samples = (int)samples;
    o.threads = (int)threads;
    o.tile_size = (int)tile;
    o.ao_distance = ao_distance;
    stage_clock clock1 = {0, 0};
    o.progress = on_progress;
    o.progress_user = &clock1;
    mb_bake_result res;
    if (mb_bake(&low, &high, &o, &res, &err) != MB_OK) {
        fprintf(stderr, "bench_ao: mb_bake: %s\n", err.message);
        return 1;
    }
    uint64_t peak = have_reset ? proc_status_bytes("VmHWM") : mb_peak_rss_bytes();
    const mb_bake_stats *st = &res.stats;
    printf("mb_bake: %dx%d, %d samples, %d threads: scene build %.2f s, bake %.2f s, padding %.3f s\n",
           st->width, st->height, st->samples, st->threads, st->seconds_scene_build, st->seconds_bake,
           st->seconds_padding);
    printf("mb_bake: AO distance %g, %llu AO rays + %llu projection rays, %llu covered texels, %llu misses\n",
           st->ao_distance, (unsigned long long)st->rays_ao, (unsigned long long)st->rays_projection,
           (unsigned long long)st->covered_texels, (unsigned long long)st->miss_texels);

    /* ---- 2. the raw paths on the same scene setup and the same rays */
    mb_scene scene;
    mb_scene_options so = {.threads = (int)threads};
    if (mb_scene_create(&scene, &high, &so, &err) != MB_OK || mb_scene_build(&scene, &err) != MB_OK) {
        fprintf(stderr, "bench_ao: scene: %s\n", err.message);
        return 1;
    }
    long long bvh_bytes = atomic_load(&scene.embree_bytes);
    bench_hits hits;
    const double project_c0 = bench_cpu_seconds();
    if (bench_collect_hits(&scene, &low, st->width, st->height, st->tile_size, st->ray_front, st->ray_back,
                           (int)threads, &hits, &err) != MB_OK) {
        fprintf(stderr, "bench_ao: %s\n", err.message);
        return 1;
    }
    const double project_cpu = bench_cpu_seconds() - project_c0; /* the bake's projection, alone */
    mb_sampler sampler;
    mb_sampler_init(&sampler, st->sampler, st->seed); /* the bake's own */
    const float tfar = mb_scene_local_distance(&scene, st->ao_distance); /* rays run in the unit frame */
    const uint32_t n = (uint32_t)st->samples;
    /* The bake's open rays, from its AO plane: every raw path must find exactly as many. */
    uint64_t bake_open = 0;
    for (size_t k = 0; k < hits.count; ++k)
        bake_open += (uint64_t)llround(res.signals[MB_SIG_AO][hits.items[k].texel] * n);

    /* Each hit's open rays through rtcOccluded1 (paths[0]): the bake's AO of every texel must be
     * exactly that fraction, bit for bit. */
    uint32_t *hit_open = malloc((hits.count ? hits.count : 1) * sizeof *hit_open);
    if (!hit_open) {
        fprintf(stderr, "bench_ao: out of memory\n");
        return 1;
    }
    /* Runs alternate (bake, then every path, repeat times); the best of each counts, as the
     * machine is shared. */
    int path_count;
    const bench_path *paths = bench_paths(&path_count);
    path_best best[16];
    double best_bake = st->seconds_bake, best_bake_cpu = clock1.cpu_end - clock1.cpu_start;
    for (long rep = 0; rep < repeat; ++rep) {
        if (rep > 0) {
            stage_clock c = {0, 0};
            o.progress_user = &c;
            mb_bake_result again;
            if (mb_bake(&low, &high, &o, &again, &err) != MB_OK) {
                fprintf(stderr, "bench_ao: mb_bake: %s\n", err.message);
                return 1;
            }
            best_bake = fmin(best_bake, again.stats.seconds_bake);
            best_bake_cpu = fmin(best_bake_cpu, c.cpu_end - c.cpu_start);
            mb_bake_result_free(&again);
        }
        for (int p = 0; p < path_count; ++p) {
            bench_trace_result r = bench_trace(&paths[p], &scene, &hits, &sampler, tfar, n, (int)threads,
                                               p == 0 ? hit_open : NULL);
            if (!r.rays) {
                fprintf(stderr, "bench_ao: out of memory tracing %s\n", paths[p].name);
                return 1;
            }
            best_of(&best[p], &r, rep == 0);
        }
        printf("run %ld of %ld done (load average %s)\n", rep + 1, repeat, load_average());
    }

    /* ---- 3. the table: Mrays/s per CPU second is the rate of one busy core */
    const double bake_core = (double)st->rays_ao / best_bake_cpu, bake_wall = (double)st->rays_ao / best_bake;
    int best_path = 0, mismatch = 0;
    printf("\n%d threads, %llu rays per path, best of %ld runs; per core = rays / CPU seconds\n\n", (int)threads,
           (unsigned long long)st->rays_ao, repeat);
    printf("| path | wall s | CPU s | Mrays/s per core | Mrays/s wall | open rays |\n|---|---:|---:|---:|---:|---|\n");
    printf("| mb_bake (bake stage: raster, projection, AO) | %.2f | %.2f | %.2f | %.2f | %llu |\n", best_bake,
           best_bake_cpu, bake_core * 1e-6, bake_wall * 1e-6, (unsigned long long)bake_open);
    for (int p = 0; p < path_count; ++p) {
        const path_best *b = &best[p];
        int ok = b->open == bake_open && b->rays == st->rays_ao && !b->unequal;
        mismatch |= !ok;
        if (b->rays / b->cpu > best[best_path].rays / best[best_path].cpu)
            best_path = p;
        printf("| %s | %.2f | %.2f | %.2f | %.2f | %llu%s |\n", paths[p].name, b->wall, b->cpu,
               (double)b->rays / b->cpu * 1e-6, (double)b->rays / b->wall * 1e-6, (unsigned long long)b->open,
               ok ? " (= bake)" : " MISMATCH");
    }
    const path_best *bp = &best[best_path];
    printf("\nbest raw path: %s, %.2f Mrays/s per core\n", paths[best_path].name, (double)bp->rays / bp->cpu * 1e-6);
    printf("ratio mb_bake / best raw path: %.3f per core, %.3f wall (target >= 0.9)\n",
           bake_core / ((double)bp->rays / bp->cpu), bake_wall / ((double)bp->rays / bp->wall));
    printf("the projection alone (%llu rays, as the bake projects): %.2f CPU s; ratio mb_bake / (projection + "
           "best raw path): %.3f per core\n", (unsigned long long)hits.projection_rays, project_cpu,
           (project_cpu + bp->cpu) / best_bake_cpu);
    const path_best *own = &best[bench_bake_path()];
    printf("ratio mb_bake / %s: %.3f per core, %.3f wall\n", paths[bench_bake_path()].name,
           bake_core / ((double)own->rays / own->cpu), bake_wall / ((double)own->rays / own->wall));
    size_t texels_differ = 0;
    for (size_t k = 0; k < hits.count; ++k) {
        const float want = (float)((double)hit_open[k] / (double)n), got = res.signals[MB_SIG_AO][hits.items[k].texel];
        texels_differ += memcmp(&want, &got, sizeof want) != 0;
    }
    free(hit_open);
    mismatch |= texels_differ != 0;
    printf("check: %zu of %zu texels' AO differ in any bit from their rtcOccluded1 rays' open fraction\n",
           texels_differ, hits.count);
    if (mismatch)
        printf("MISMATCH: some path's open count differs from the bake's %llu (or from its own earlier run)\n",
               (unsigned long long)bake_open);
    else
        printf("check: every path's open count equals the bake's (%llu of %llu rays)\n",
               (unsigned long long)bake_open, (unsigned long long)st->rays_ao);

    /* The single-ray loop on a non-robust, high-quality BVH: what robust mode costs. */
    {
        mb_scene fast;
        mb_scene_options fo = {.threads = (int)threads, .bvh = MB_SCENE_NOT_ROBUST | MB_SCENE_QUALITY_HIGH};
        double tb = mb_seconds_now();
        if (mb_scene_create(&fast, &high, &fo, &err) != MB_OK || mb_scene_build(&fast, &err) != MB_OK) {
            fprintf(stderr, "bench_ao: scene: %s\n", err.message);
            return 1;
        }
        tb = mb_seconds_now() - tb;
        bench_trace_result rf = bench_trace(&paths[0], &fast, &hits, &sampler, tfar, n, (int)threads, NULL);
        printf("non-robust BVH (quality high): build %.2f s, %.1f B/triangle; rtcOccluded1 %.2f s (%.2f CPU s) = "
               "%.2f Mrays/s per core, open fraction %.4f\n", tb,
               (double)atomic_load(&fast.embree_bytes) / (double)high.triangle_count, rf.wall, rf.cpu,
               (double)rf.rays / rf.cpu * 1e-6, (double)rf.open / (double)rf.rays);
        mb_scene_free(&fast);
    }
    double target = 150.0 * (double)high.triangle_count + 16.0 * (double)st->texels;
    double mesh_bytes = (double)high.vertex_count * (24 + (high.normals ? 12 : 0)) + 12.0 * high.triangle_count;
    double data = (double)peak - (double)rss_start; /* meshes + everything the bake allocated */
    printf("memory: RSS at start %.1f MB (libraries), before mb_bake %.1f MB (the high poly's arrays %.1f MB), "
           "peak during mb_bake %.1f MB\n",
           rss_start / 1048576.0, rss_before / 1048576.0, mesh_bytes / 1048576.0, peak / 1048576.0);
    printf("memory: Embree scene %.1f MB = %.1f B/triangle\n", bvh_bytes / 1048576.0,
           (double)bvh_bytes / (double)high.triangle_count);
    printf("memory: peak - start = %.1f MB = %.1f B per high triangle after 16 B per texel; target "
           "150*tris + 16*texels = %.1f MB: %s (bake alone: %.1f B per triangle)\n",
           data / 1048576.0, (data - 16.0 * (double)st->texels) / (double)high.triangle_count,
           target / 1048576.0, data <= target ? "within" : "OVER",
           ((double)peak - (double)rss_before - 16.0 * (double)st->texels) / (double)high.triangle_count);
    bench_hits_free(&hits);
    mb_scene_free(&scene);
    mb_bake_result_free(&res);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
    return mismatch ? 1 : 0;
}
