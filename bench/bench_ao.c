/* bench_ao.c - how close mb_bake's AO throughput comes to a raw Embree loop, and its memory.
 *
 * 1. Builds the sculpt fixture (>= 2M high-poly triangles; a displaced sphere if the fixture is
 *    unavailable) and bakes AO through mb_bake: AO rays / bake seconds (the bake's time includes
 *    rasterization, projection and bookkeeping: that is the overhead measured).
 * 2. On the same mesh, the same Embree scene setup and thread count, traces the same rays in a
 *    bare rtcOccluded1 loop: the bake's own hit points (projected beforehand, untimed), the same
 *    cosine directions from the same counter-based stream, the same tfar, in the same tile order.
 * Prints both rates, their ratio (target >= 0.9), peak RSS of the bake and the memory target
 * 150 bytes per high-poly triangle + 16 per texel.
 *
 * usage: bench_ao [--triangles N] [--size N] [--samples N] [--threads N] [--tile-size N] [--repeat N]
 * (defaults: 2100000 triangles, 512, 64 samples, all cores, the bake's default tile, 2 repeats)
 */
#define _XOPEN_SOURCE 700
#include "bake/ao.h"
#include "bake/project.h"
#include "bake/raster.h"
#include "bake/sampler.h"
#include "bake/scene.h"
#include "fixtures/fixtures.h"

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#if defined(__SSE2__) || defined(__x86_64__)
#include <pmmintrin.h>
#include <xmmintrin.h>
#endif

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

typedef struct raw_hit {
    float org[3], t[3], b[3];
    mb_surface_hit hit;
    uint64_t texel;
} raw_hit;

/* Process CPU seconds (user + system, all threads): less sensitive than wall time to the other
 * processes sharing the machine. */
static double cpu_seconds(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec + (double)ru.ru_stime.tv_sec +
           1e-6 * (double)ru.ru_stime.tv_usec;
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
        c->cpu_start = cpu_seconds();
    if (fraction == 1)
        c->cpu_end = cpu_seconds();
}

typedef struct raw_result { double wall, cpu; uint64_t rays, open; } raw_result;

/* The bare loop: the same rays as the bake's AO pass, straight into rtcOccluded1. */
static raw_result raw_trace(const mb_scene *scene, const raw_hit *hits, size_t n_hits,
                            const mb_sampler *sampler, float tfar, uint32_t n, int threads)
{
    uint64_t raw_rays = 0, raw_open = 0;
    double t0 = mb_seconds_now(), c0 = cpu_seconds();
#pragma omp parallel num_threads(threads) reduction(+ : raw_rays, raw_open)
    {
#if defined(__SSE2__) || defined(__x86_64__)
        _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
        _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
#endif
        struct RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
#pragma omp for schedule(dynamic, 256)
        for (size_t k = 0; k < n_hits; ++k) {
            const raw_hit *rh = &hits[k];
            for (uint32_t i = 0; i < n; ++i) {
                float uv[2], dir[3];
                sampler->point(sampler, rh->texel, i, n, uv);
                mb_ao_direction(&rh->hit, rh->t, rh->b, uv, dir);
                struct RTCRay ray;
                ray.org_x = rh->org[0], ray.org_y = rh->org[1], ray.org_z = rh->org[2];
                ray.dir_x = dir[0], ray.dir_y = dir[1], ray.dir_z = dir[2];
                ray.tnear = 0, ray.tfar = tfar, ray.time = 0;
                ray.mask = 0xffffffffu, ray.id = 0, ray.flags = 0;
                rtcOccluded1(scene->scene, &ctx, &ray);
                raw_open += ray.tfar >= 0;
            }
            raw_rays += n;
        }
    }
    raw_result r = {mb_seconds_now() - t0, cpu_seconds() - c0, raw_rays, raw_open};
    return r;
}

int main(int argc, char **argv)
{
    long triangles = 2100000, size = 512, samples = 64, threads = omp_get_num_procs(), tile = 0, repeat = 2;
    for (int i = 1; i + 1 < argc; i += 2) {
        long *dst = !strcmp(argv[i], "--triangles") ? &triangles : !strcmp(argv[i], "--size") ? &size
                  : !strcmp(argv[i], "--samples") ? &samples : !strcmp(argv[i], "--threads") ? &threads
                  : !strcmp(argv[i], "--tile-size") ? &tile : !strcmp(argv[i], "--repeat") ? &repeat : NULL;
        if (!dst) {
            fprintf(stderr, "usage: bench_ao [--triangles N] [--size N] [--samples N] [--threads N] [--tile-size N] [--repeat N]\n");
            return 2;
        }
        *dst = atol(argv[i + 1]);
    }
    /* The process's own footprint (code of Embree, OIIO, OpenMesh...) is not bake data. */
    uint64_t rss_start = proc_status_bytes("VmRSS");
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    double t0 = mb_seconds_now();
    const char *source = "mb_fixture_sculpt";
    if (mb_fixture_sculpt((size_t)triangles, &low, &high, &err) != MB_OK) {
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

    /* ---- 1. the product: mb_bake */
    int have_reset = reset_peak_rss();
    uint64_t rss_before = proc_status_bytes("VmRSS");
    mb_bake_options o;
    memset(&o, 0, sizeof o);
    o.width = o.height = (int)size;
    o.samples = (int)samples;
    o.threads = (int)threads;
    o.tile_size = (int)tile;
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
    printf("mb_bake: %llu AO rays + %llu projection rays, %llu covered texels, %llu misses\n",
           (unsigned long long)st->rays_ao, (unsigned long long)st->rays_projection,
           (unsigned long long)st->covered_texels, (unsigned long long)st->miss_texels);

    /* ---- 2. the raw loop on the same scene setup and the same rays */
    mb_scene scene;
    mb_scene_options so = {(int)threads, NULL, 0, 0, NULL, NULL};
    if (mb_scene_create(&scene, &high, &so, &err) != MB_OK || mb_scene_build(&scene, &err) != MB_OK) {
        fprintf(stderr, "bench_ao: scene: %s\n", err.message);
        return 1;
    }
    long long bvh_bytes = atomic_load(&scene.embree_bytes);
    float *normals = malloc(3 * low.vertex_count * sizeof(float));
    mb_raster_bins bins;
    if (!normals || mb_mesh_welded_normals(&low, normals, &err) != MB_OK ||
        mb_raster_bins_build(&low, st->width, st->height, st->tile_size, &bins, &err) != MB_OK) {
        fprintf(stderr, "bench_ao: setup: %s\n", err.message);
        return 1;
    }
    mb_projector pr = {&scene, &low, normals, NULL, (float)st->ray_front, (float)st->ray_back,
                       MB_BACKFACE_FLIP};
    size_t ts = (size_t)st->tile_size, n_hits = 0;
    raw_hit *hits = malloc((size_t)st->texels * sizeof *hits);
    mb_texel_sample *samples_buf = malloc(ts * ts * sizeof *samples_buf);
    if (!hits || !samples_buf) {
        fprintf(stderr, "bench_ao: out of memory\n");
        return 1;
    }
    uint64_t proj_rays = 0;
    for (int tile = 0; tile < bins.tiles_x * bins.tiles_y; ++tile) {
        int x0, y0, w, h;
        mb_raster_tile_stats rs;
        mb_raster_tile(&low, &bins, tile, 1, samples_buf, &rs);
        mb_raster_tile_rect(&bins, tile, &x0, &y0, &w, &h);
        for (int i = 0; i < w * h; ++i) {
            raw_hit *rh = &hits[n_hits];
            if (samples_buf[i].triangle == MB_NO_TRIANGLE ||
                !mb_project_sample(&pr, &samples_buf[i], &rh->hit, &proj_rays))
                continue;
            rh->texel = (uint64_t)(y0 + i / w) * (uint64_t)st->width + (uint64_t)(x0 + i % w);
            mb_orthonormal_basis(rh->hit.shading_normal, rh->t, rh->b);
            mb_offset_ray_origin(rh->hit.position, rh->hit.geometric_normal, rh->hit.extent, rh->org);
            ++n_hits;
        }
    }
    mb_sampler sampler;
    mb_sampler_init(&sampler, st->sampler, st->seed); /* the bake's own */
    const float tfar = mb_scene_local_distance(&scene, st->ao_distance); /* rays run in the unit frame */
    const uint32_t n = (uint32_t)st->samples;

    /* Alternate raw and bake runs; the best of each counts (the machine is shared). */
    raw_result raw = raw_trace(&scene, hits, n_hits, &sampler, tfar, n, (int)threads);
    const uint64_t first_raw_open = raw.open;
    int unequal_runs = 0; /* raw runs whose open count differs from the first's */
    printf("run 1: mb_bake %.2f s (%.2f CPU s), raw %.2f s (%.2f CPU s)\n", st->seconds_bake,
           clock1.cpu_end - clock1.cpu_start, raw.wall, raw.cpu);
    double best_bake = st->seconds_bake, best_bake_cpu = clock1.cpu_end - clock1.cpu_start;
    for (long rep = 1; rep < repeat; ++rep) {
        stage_clock c = {0, 0};
        o.progress_user = &c;
        mb_bake_result again;
        if (mb_bake(&low, &high, &o, &again, &err) != MB_OK) {
            fprintf(stderr, "bench_ao: mb_bake: %s\n", err.message);
            return 1;
        }
        raw_result r2 = raw_trace(&scene, hits, n_hits, &sampler, tfar, n, (int)threads);
        printf("run %ld: mb_bake %.2f s (%.2f CPU s), raw %.2f s (%.2f CPU s)\n", rep + 1,
               again.stats.seconds_bake, c.cpu_end - c.cpu_start, r2.wall, r2.cpu);
        best_bake = fmin(best_bake, again.stats.seconds_bake);
        best_bake_cpu = fmin(best_bake_cpu, c.cpu_end - c.cpu_start);
        unequal_runs += r2.open != first_raw_open;
        raw.wall = fmin(raw.wall, r2.wall);
        raw.cpu = fmin(raw.cpu, r2.cpu);
        mb_bake_result_free(&again);
    }
    /* The same raw loop on a non-robust, high-quality BVH: what robust mode costs. */
    {
        mb_scene fast;
        mb_scene_options fo = {(int)threads, NULL, 0, 1, NULL, NULL};
        double tb = mb_seconds_now();
        if (mb_scene_create(&fast, &high, &fo, &err) != MB_OK || mb_scene_build(&fast, &err) != MB_OK) {
            fprintf(stderr, "bench_ao: scene: %s\n", err.message);
            return 1;
        }
        tb = mb_seconds_now() - tb;
        raw_result rf = raw_trace(&fast, hits, n_hits, &sampler, tfar, n, (int)threads);
        printf("non-robust BVH (quality high): build %.2f s, %.1f B/triangle; raw %.2f s (%.2f CPU s) = "
               "%.2f Mrays/s, open fraction %.4f\n", tb,
               (double)atomic_load(&fast.embree_bytes) / (double)high.triangle_count, rf.wall, rf.cpu,
               (double)rf.rays / rf.wall * 1e-6, (double)rf.open / (double)rf.rays);
        mb_scene_free(&fast);
    }
    uint64_t raw_rays = raw.rays, raw_open = raw.open;
    double raw_seconds = raw.wall;
    double bake_rate = (double)st->rays_ao / best_bake, raw_rate = (double)raw_rays / raw_seconds;

    /* The raw loop traced exactly the bake's rays: the open counts must agree. */
    uint64_t bake_open = 0;
    for (size_t k = 0; k < n_hits; ++k)
        bake_open += (uint64_t)llround(res.signals[MB_SIG_AO][hits[k].texel] * n);
    printf("raw rtcOccluded1: %llu rays in %.2f s (open fraction %.4f; the bake's %.4f)\n",
           (unsigned long long)raw_rays, raw_seconds, (double)raw_open / (double)raw_rays,
           (double)bake_open / (double)(n_hits * n));
    /* Every raw run traces the same rays, so every run's count must match the bake's. */
    int open_mismatch = bake_open != raw_open || unequal_runs || st->rays_ao != raw_rays;
    if (open_mismatch)
        printf("MISMATCH: the raw loop and mb_bake did not trace the same rays: open %llu (raw) against "
               "%llu (bake), %d repeated raw run(s) differing; rays %llu (raw) against %llu (bake)\n",
               (unsigned long long)raw_open, (unsigned long long)bake_open, unequal_runs,
               (unsigned long long)raw_rays, (unsigned long long)st->rays_ao);
    else
        printf("check: open counts agree (%llu of %llu rays)\n", (unsigned long long)raw_open,
               (unsigned long long)raw_rays);
    printf("rates (best of %ld, wall): mb_bake %.2f Mrays/s (AO rays / bake seconds), raw %.2f Mrays/s, "
           "ratio %.3f (target >= 0.9)\n", repeat, bake_rate * 1e-6, raw_rate * 1e-6, bake_rate / raw_rate);
    printf("rates (best of %ld, per CPU second): mb_bake %.2f Mrays/s, raw %.2f Mrays/s, ratio %.3f\n", repeat,
           (double)st->rays_ao / best_bake_cpu * 1e-6, (double)raw_rays / raw.cpu * 1e-6,
           raw.cpu / best_bake_cpu);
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
    free(hits);
    free(samples_buf);
    free(normals);
    mb_raster_bins_free(&bins);
    mb_scene_free(&scene);
    mb_bake_result_free(&res);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
    return open_mismatch ? 1 : 0;
}
