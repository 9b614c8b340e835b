/* bench_footprint.c - the texel footprint's accuracy and cost: |error| of normal-variance's
 * filtered smoothness against the exact answer, versus footprint positions a texel, on
 * sub-texel bumps (mb_fixture_bumps: whole and fractional periods a texel, one-way ridges,
 * random-phase waves), with the estimator the footprint replaced (a regular 4 x 4 grid of
 * positions, the 16 point projections and the same vMF fit) as the baseline of the same run.
 * Prints a Markdown table; not a test.
 *
 * Exact answer of a texel: the mean of the high poly's unit shading normals over its square by
 * the midpoint rule on 256 x 256 points (mb_fixture_bumps_mean_length), then the vMF fit with
 * base smoothness 0.5. Each fixture bakes a 16 x 16 map whose low covers 8 x 8 texels (64 texel
 * values a seed), at `seeds` seeds; max is over every texel and seed, rms and bias (mean signed
 * error) likewise. Seconds are the footprint's and normal-variance's thread-seconds per 1000
 * texels (the grid's: its rasterization, projections and fit on one thread).
 *
 * The default row is the bake's default footprint: MB_FOOTPRINT_SAMPLES_DEFAULT positions,
 * refined to MB_FOOTPRINT_SAMPLES_REFINED where they spread (every texel of these fixtures);
 * the other rows give footprint_samples, that count everywhere. "positions a texel" is the
 * footprint's rays over the texels.
 *
 * --demo DIR: the cost on the demo sculpt instead (DIR/low.obj, DIR/high.ply) at --size N
 * (1024): CPU seconds and the passes' thread-seconds of the 4 x 4 grid against the default
 * footprint and 16 and 32 everywhere, --rounds R times interleaved, as same-run ratios. With
 * --accuracy: their smoothness at base --base B (0.5) against 1024 positions everywhere.
 *
 * usage: bench_footprint [--seeds S] [--threads T] [--demo DIR [--size N] [--rounds R]
 *        [--accuracy [--base B]]]   (defaults 8, 2, 1024, 3, 0.5) */
#include "bake/project.h"
#include "bake/raster.h"
#include "bake/scene.h"
#include "demo_files.h"
#include "fixtures.h"
#include "maskbake.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define BASE 0.5
#define MAP 16
#define FIRST 4
#define COUNT 8
#define GRID 4

typedef struct tally {
    double max, sum2, sum, seconds;
    long n, texels;
} tally;

static void tally_add(tally *t, double err)
{
    t->max = fmax(t->max, fabs(err));
    t->sum2 += err * err, t->sum += err, t->n++;
}

/* The 4 x 4 grid estimator on every covered texel of a map x map bake, one thread, tile by tile
 * (64 x 64); with exact, the errors into *t; its rays into *rays. */
static int grid_estimate(const mb_mesh *low, const mb_mesh *high, int map, const double *exact, tally *t,
                         uint64_t *rays)
{
    enum { TILE = 64 };
    mb_error err = {{0}};
    mb_bake_options o;
    memset(&o, 0, sizeof o);
    mb_scene_options so;
    mb_scene_options_of_bake(&o, 1, &so);
    mb_scene scene;
    memset(&scene, 0, sizeof scene);
    float *normals = malloc(3 * low->vertex_count * sizeof *normals);
    mb_raster_bins bins;
    memset(&bins, 0, sizeof bins);
    mb_texel_sample *samples = malloc((size_t)TILE * TILE * GRID * GRID * sizeof *samples);
    if (!normals || !samples || mb_scene_create(&scene, high, &so, &err) != MB_OK || mb_scene_build(&scene, &err) != MB_OK ||
        mb_mesh_welded_normals(low, normals, &err) != MB_OK ||
        mb_raster_bins_build(low, map, map, TILE, &bins, &err) != MB_OK) {
        fprintf(stderr, "bench_footprint: %s\n", err.message);
        return 0;
    }
    double lo[3], hi[3];
    const double diag = mb_mesh_bounds(low, lo, hi);
    mb_projector p = {.scene = &scene, .low = low, .low_normals = normals, .ray_front = (float)(0.05 * diag),
                      .ray_back = (float)(0.05 * diag), .backface = MB_BACKFACE_FLIP, .rule = MB_PROJECTION_CAGE_FIRST};
    double t0 = mb_seconds_now();
    for (int tile = 0; tile < bins.tiles_x * bins.tiles_y; ++tile) {
        int x0, y0, w, h;
        mb_raster_tile_rect(&bins, tile, &x0, &y0, &w, &h);
        mb_raster_tile(low, &bins, tile, GRID, samples, NULL);
        for (int texel = 0; texel < w * h; ++texel) {
            double sum[3] = {0, 0, 0};
            int count = 0;
            mb_surface_hit hits[GRID * GRID];
            uint8_t found[GRID * GRID];
            /* the 16 projected together, as the bake's tile loop projects a row's positions */
            mb_project_samples(&p, samples + (size_t)texel * GRID * GRID, GRID * GRID, hits, found, rays, NULL);
            for (int j = 0; j < GRID * GRID; ++j) {
                if (!found[j])
                    continue;
                for (int c = 0; c < 3; ++c)
                    sum[c] += hits[j].shading_normal[c];
                count++;
            }
            if (!count)
                continue;
            const double l = sqrt(sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]) / count;
            /* float, as the pass stores it */
            const float smoothness = (float)mb_fixture_smoothness_of_length(l, BASE);
            if (exact)
                tally_add(t, (double)smoothness - exact[(size_t)(y0 + texel / w) * (size_t)map + (size_t)(x0 + texel % w)]);
            t->texels++;
        }
    }
    t->seconds += mb_seconds_now() - t0;
    mb_raster_bins_free(&bins);
    mb_scene_free(&scene);
    free(normals);
    free(samples);
    return 1;
}

static void print_row(const char *name, const char *estimator, double positions, const tally *t)
{
    printf("| %s | %s | %.1f | %.4f | %.4f | %+.4f | %.3f |\n", name, estimator, positions, t->max, sqrt(t->sum2 / t->n),
           t->sum / t->n, 1000.0 * t->seconds / (double)t->texels);
}

/* One bake of normal-variance at footprint_samples `count` (0: the default, refined); its
 * thread-seconds (the footprint's and the pass's) and footprint rays into *seconds, *rays. */
static int bake_nv(const mb_mesh *low, const mb_mesh *high, int map, int threads, uint64_t seed, int count,
                   double base, mb_bake_result *res, double *seconds, uint64_t *rays)
{
    mb_error err = {{0}};
    mb_bake_options o;
    memset(&o, 0, sizeof o);
    o.width = o.height = map;
    o.padding = MB_PADDING_NONE;
    o.threads = threads;
    o.seed = seed;
    o.signals_given = 1;
    o.signals = MB_SIGNAL_BIT(MB_SIG_FILTERED_SMOOTHNESS);
    o.has_base_smoothness = 1;
    o.base_smoothness = (float)base;
    o.footprint_samples = count;
    if (mb_bake(low, high, &o, res, &err) != MB_OK) {
        fprintf(stderr, "bench_footprint: %s\n", err.message);
        return 0;
    }
    for (int p = 0; p < res->stats.pass_count; ++p) {
        *seconds += res->stats.passes[p].seconds;
        *rays += res->stats.passes[p].rays;
    }
    return 1;
}

/* The process's CPU seconds so far (every thread's): what a call costs on a machine whose other
 * load would inflate wall seconds. */
static double cpu_seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* --demo: normal-variance's cost on the demo sculpt, the 4 x 4 grid against the default
 * footprint and fixed counts, `rounds` times interleaved: CPU seconds of each whole call (scene
 * build included in both), and the passes' own thread-seconds (wall time inside them). */
/* The estimators the --demo modes compare: the default, and 16 and 32 everywhere. */
static const int demo_counts[] = {0, 16, 32};
enum { N = sizeof demo_counts / sizeof demo_counts[0] };

/* The first cell of an estimator's row (footprint_samples `count`, 0: the default). */
static void print_estimator(int count)
{
    if (count)
        printf("| footprint, %d everywhere | ", count);
    else
        printf("| footprint, default (%d, %u where they spread) | ", MB_FOOTPRINT_SAMPLES_DEFAULT,
               MB_FOOTPRINT_SAMPLES_REFINED);
}

static int demo_cost(const char *demo, const mb_mesh *low, const mb_mesh *high, int size, int threads, int rounds)
{
    const int *counts = demo_counts;
    double grid_s = 0, s[N] = {0}, grid_cpu = 0, cpu[N] = {0};
    uint64_t grid_rays = 0, rays[N] = {0};
    long texels = 0;
    for (int r = 0; r < rounds; ++r) {
        tally g;
        memset(&g, 0, sizeof g);
        double c0 = cpu_seconds();
        if (!grid_estimate(low, high, size, NULL, &g, &grid_rays))
            return 1;
        grid_cpu += cpu_seconds() - c0;
        grid_s += g.seconds, texels = g.texels;
        for (int k = 0; k < N; ++k) {
            mb_bake_result res;
            c0 = cpu_seconds();
            if (!bake_nv(low, high, size, threads, 0, counts[k], BASE, &res, &s[k], &rays[k]))
                return 1;
            cpu[k] += cpu_seconds() - c0;
            mb_bake_result_free(&res);
        }
    }
    printf("demo %s at %d x %d, %ld texels with a value, %d rounds, bakes on %d threads (the grid on 1); seconds "
           "summed over the rounds\n\n",
           demo, size, size, texels, rounds, threads);
    printf("| estimator | rays a texel | CPU seconds | vs the 4 x 4 grid | thread-seconds in the passes | vs the 4 x 4 "
           "grid |\n|---|---:|---:|---:|---:|---:|\n");
    printf("| 4 x 4 grid (before) | %.2f | %.2f | 1 | %.2f | 1 |\n", (double)grid_rays / rounds / texels, grid_cpu,
           grid_s);
    for (int k = 0; k < N; ++k) {
        print_estimator(counts[k]);
        printf("%.2f | %.2f | %.2fx | %.2f | %.2fx |\n", (double)rays[k] / rounds / texels, cpu[k], cpu[k] / grid_cpu,
               s[k], s[k] / grid_s);
    }
    return 0;
}

/* --demo with --accuracy: the demo's filtered smoothness at base `base` against 1024 positions
 * everywhere (seed 0 for all, so the default's refined texels are the reference's own and the
 * figures are those of the texels it leaves at its first positions). */
static int demo_accuracy(const char *demo, const mb_mesh *low, const mb_mesh *high, int size, int threads,
                         double base)
{
    const int *counts = demo_counts;
    mb_bake_result ref;
    double seconds = 0;
    uint64_t rays = 0;
    if (!bake_nv(low, high, size, threads, 0, MB_FOOTPRINT_SAMPLES_REFINED, base, &ref, &seconds, &rays))
        return 1;
    printf("demo %s at %d x %d, base smoothness %.2f, against %u positions everywhere\n\n", demo, size, size, base,
           MB_FOOTPRINT_SAMPLES_REFINED);
    printf("| estimator | rays a texel | max abs error | rms error | mean error | texels over 0.01 |\n"
           "|---|---:|---:|---:|---:|---:|\n");
    for (int k = 0; k < N; ++k) {
        mb_bake_result res;
        rays = 0;
        if (!bake_nv(low, high, size, threads, 0, counts[k], base, &res, &seconds, &rays))
            return 1;
        tally t;
        memset(&t, 0, sizeof t);
        long over = 0;
        for (size_t i = 0; i < (size_t)size * size; ++i)
            if (res.coverage[i] && !res.miss[i]) {
                const double e = (double)res.signals[MB_SIG_FILTERED_SMOOTHNESS][i] - ref.signals[MB_SIG_FILTERED_SMOOTHNESS][i];
                tally_add(&t, e);
                over += fabs(e) > 0.01;
            }
        print_estimator(counts[k]);
        printf("%.2f | %.4f | %.5f | %+.5f | %ld |\n", (double)rays / (double)t.n, t.max, sqrt(t.sum2 / t.n),
               t.sum / t.n, over);
        mb_bake_result_free(&res);
    }
    mb_bake_result_free(&ref);
    return 0;
}

int main(int argc, char **argv)
{
    int seeds = 8, threads = 2, size = 1024, rounds = 3, accuracy = 0;
    double base = BASE;
    const char *demo = NULL;
    for (int i = 1; i < argc; ++i) {
        if (i + 1 < argc && !strcmp(argv[i], "--seeds"))
            seeds = atoi(argv[++i]);
        else if (i + 1 < argc && !strcmp(argv[i], "--threads"))
            threads = atoi(argv[++i]);
        else if (i + 1 < argc && !strcmp(argv[i], "--demo"))
            demo = argv[++i];
        else if (i + 1 < argc && !strcmp(argv[i], "--size"))
            size = atoi(argv[++i]);
        else if (i + 1 < argc && !strcmp(argv[i], "--rounds"))
            rounds = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--accuracy"))
            accuracy = 1;
        else if (i + 1 < argc && !strcmp(argv[i], "--base"))
            base = atof(argv[++i]);
        else {
            fprintf(stderr, "usage: bench_footprint [--seeds S] [--threads T] [--demo DIR [--size N] [--rounds R] "
                            "[--accuracy [--base B]]]\n");
            return 2;
        }
    }
    if (seeds < 1 || threads < 1 || size < 1 || size > 16384 || rounds < 1 || !(base >= 0 && base <= 1)) {
        fprintf(stderr, "bench_footprint: seeds, threads, size and rounds must be >= 1 (size <= 16384), base in [0, 1]\n");
        return 2;
    }
    if (demo) {
        mb_mesh low = {0}, high = {0};
        mb_error err = {{0}};
        if (bench_load_demo(demo, &low, &high, &err) != MB_OK) {
            fprintf(stderr, "bench_footprint: %s\n", err.message);
            return 3;
        }
        const int r = accuracy ? demo_accuracy(demo, &low, &high, size, threads, base)
                               : demo_cost(demo, &low, &high, size, threads, rounds);
        mb_mesh_free(&low), mb_mesh_free(&high);
        return r;
    }
    static const struct {
        const char *name;
        mb_bumps_kind kind;
        double periods;
    } cases[] = {
        {"eggcrate 2", MB_BUMPS_EGGCRATE, 2},     {"eggcrate 3", MB_BUMPS_EGGCRATE, 3},
        {"eggcrate 4", MB_BUMPS_EGGCRATE, 4},     {"eggcrate 4.37", MB_BUMPS_EGGCRATE, 4.37},
        {"eggcrate 5.3", MB_BUMPS_EGGCRATE, 5.3}, {"eggcrate 6", MB_BUMPS_EGGCRATE, 6},
        {"ridges 2", MB_BUMPS_RIDGES, 2},         {"ridges 4.37", MB_BUMPS_RIDGES, 4.37},
        {"ridges 6", MB_BUMPS_RIDGES, 6},         {"random 3", MB_BUMPS_RANDOM, 3},
        {"random 6", MB_BUMPS_RANDOM, 6},
    };
    /* 0: the default (refined where the first positions spread); the others everywhere */
    static const int counts[] = {0, 16, 32, 64, 128, 256, 512, 1024};
    enum { NCOUNT = sizeof counts / sizeof counts[0] };
    tally worst[NCOUNT + 1];
    memset(worst, 0, sizeof worst);
    printf("| fixture | estimator | positions a texel | max abs error | rms error | bias | thread-s / 1000 texels |\n");
    printf("|---|---|---:|---:|---:|---:|---:|\n");
    for (size_t ci = 0; ci < sizeof cases / sizeof cases[0]; ++ci) {
        mb_bumps b;
        memset(&b, 0, sizeof b);
        b.kind = cases[ci].kind, b.periods = cases[ci].periods, b.map = MAP, b.first = FIRST, b.count = COUNT, b.seed = 3;
        mb_mesh low = {0}, high = {0};
        mb_error err = {{0}};
        if (mb_fixture_bumps(&b, &low, &high, &err) != MB_OK) {
            fprintf(stderr, "bench_footprint: %s\n", err.message);
            return 1;
        }
        double exact[MAP * MAP];
        for (int j = 0; j < MAP; ++j)
            for (int i = 0; i < MAP; ++i)
                exact[j * MAP + i] = i >= FIRST && i < FIRST + COUNT && j >= FIRST && j < FIRST + COUNT
                                         ? mb_fixture_smoothness_of_length(mb_fixture_bumps_mean_length(&b, &high, i, j, 256, 0), BASE)
                                         : BASE;
        tally grid;
        memset(&grid, 0, sizeof grid);
        uint64_t grid_rays = 0;
        if (!grid_estimate(&low, &high, MAP, exact, &grid, &grid_rays))
            return 1;
        print_row(cases[ci].name, "4 x 4 grid (before)", 16, &grid);
        worst[NCOUNT].max = fmax(worst[NCOUNT].max, grid.max);
        for (int k = 0; k < NCOUNT; ++k) {
            tally t;
            memset(&t, 0, sizeof t);
            uint64_t rays = 0;
            for (int s = 0; s < seeds; ++s) {
                mb_bake_result res;
                if (!bake_nv(&low, &high, MAP, threads, (uint64_t)s * 7919u + 1u, counts[k], BASE, &res, &t.seconds,
                             &rays))
                    return 1;
                for (size_t i = 0; i < (size_t)MAP * MAP; ++i)
                    if (res.coverage[i] && !res.miss[i]) {
                        tally_add(&t, res.signals[MB_SIG_FILTERED_SMOOTHNESS][i] - exact[i]);
                        t.texels++;
                    }
                mb_bake_result_free(&res);
            }
            print_row(cases[ci].name, counts[k] ? "footprint" : "footprint, default (refined)",
                      (double)rays / (double)t.texels, &t);
            worst[k].max = fmax(worst[k].max, t.max);
        }
        mb_mesh_free(&low), mb_mesh_free(&high);
    }
    printf("\nworst max abs error over the fixtures: 4 x 4 grid %.4f", worst[NCOUNT].max);
    for (int k = 0; k < NCOUNT; ++k)
        if (counts[k])
            printf(", %d: %.4f", counts[k], worst[k].max);
        else
            printf(", default: %.4f", worst[k].max);
    printf("\n");
    return 0;
}
