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
 * usage: bench_footprint [--seeds S] [--threads T]   (defaults 8, 2) */
#include "bake/project.h"
#include "bake/raster.h"
#include "bake/scene.h"
#include "fixtures.h"
#include "maskbake.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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

/* The 4 x 4 grid estimator on every covered texel; errors into *t. */
static int grid_estimate(const mb_mesh *low, const mb_mesh *high, const double *exact, tally *t)
{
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
    mb_texel_sample *samples = malloc((size_t)MAP * MAP * GRID * GRID * sizeof *samples);
    if (!normals || !samples || mb_scene_create(&scene, high, &so, &err) != MB_OK || mb_scene_build(&scene, &err) != MB_OK ||
        mb_mesh_welded_normals(low, normals, &err) != MB_OK ||
        mb_raster_bins_build(low, MAP, MAP, MAP, &bins, &err) != MB_OK) {
        fprintf(stderr, "bench_footprint: %s\n", err.message);
        return 0;
    }
    double lo[3], hi[3];
    const double diag = mb_mesh_bounds(low, lo, hi);
    mb_projector p = {.scene = &scene, .low = low, .low_normals = normals, .ray_front = (float)(0.05 * diag),
                      .ray_back = (float)(0.05 * diag), .backface = MB_BACKFACE_FLIP, .rule = MB_PROJECTION_NEAREST};
    double t0 = mb_seconds_now();
    mb_raster_tile(low, &bins, 0, GRID, samples, NULL);
    uint64_t rays = 0;
    for (int texel = 0; texel < MAP * MAP; ++texel) {
        double sum[3] = {0, 0, 0};
        int count = 0;
        for (int j = 0; j < GRID * GRID; ++j) {
            const mb_texel_sample *s = &samples[(size_t)texel * GRID * GRID + (size_t)j];
            mb_surface_hit hit;
            if (s->triangle == MB_NO_TRIANGLE || !mb_project_sample(&p, s, &hit, &rays))
                continue;
            for (int c = 0; c < 3; ++c)
                sum[c] += hit.shading_normal[c];
            count++;
        }
        if (!count)
            continue;
        const double l = sqrt(sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]) / count;
        /* float, as the pass stores it */
        tally_add(t, (double)(float)mb_fixture_smoothness_of_length(l, BASE) - exact[texel]);
        t->texels++;
    }
    t->seconds += mb_seconds_now() - t0;
    mb_raster_bins_free(&bins);
    mb_scene_free(&scene);
    free(normals);
    free(samples);
    return 1;
}

static void print_row(const char *name, const char *estimator, int positions, const tally *t)
{
    printf("| %s | %s | %d | %.4f | %.4f | %+.4f | %.3f |\n", name, estimator, positions, t->max, sqrt(t->sum2 / t->n),
           t->sum / t->n, 1000.0 * t->seconds / (double)t->texels);
}

int main(int argc, char **argv)
{
    int seeds = 8, threads = 2;
    for (int i = 1; i < argc; ++i) {
        if (i + 1 < argc && !strcmp(argv[i], "--seeds"))
            seeds = atoi(argv[++i]);
        else if (i + 1 < argc && !strcmp(argv[i], "--threads"))
            threads = atoi(argv[++i]);
        else {
            fprintf(stderr, "usage: bench_footprint [--seeds S] [--threads T]\n");
            return 2;
        }
    }
    if (seeds < 1 || threads < 1) {
        fprintf(stderr, "bench_footprint: seeds and threads must be >= 1\n");
        return 2;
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
    static const int counts[] = {16, 32, 64, 128, 256, 512};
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
        if (!grid_estimate(&low, &high, exact, &grid))
            return 1;
        print_row(cases[ci].name, "4 x 4 grid (before)", 16, &grid);
        worst[NCOUNT].max = fmax(worst[NCOUNT].max, grid.max);
        for (int k = 0; k < NCOUNT; ++k) {
            tally t;
            memset(&t, 0, sizeof t);
            for (int s = 0; s < seeds; ++s) {
                mb_bake_options o;
                memset(&o, 0, sizeof o);
                o.width = o.height = MAP;
                o.padding = MB_PADDING_NONE;
                o.threads = threads;
                o.seed = (uint64_t)s * 7919u + 1u;
                o.signals_given = 1;
                o.signals = MB_SIGNAL_BIT(MB_SIG_FILTERED_SMOOTHNESS);
                o.has_base_smoothness = 1;
                o.base_smoothness = (float)BASE;
                o.footprint_samples = counts[k];
                mb_bake_result res;
                if (mb_bake(&low, &high, &o, &res, &err) != MB_OK) {
                    fprintf(stderr, "bench_footprint: %s\n", err.message);
                    return 1;
                }
                for (size_t i = 0; i < (size_t)MAP * MAP; ++i)
                    if (res.coverage[i] && !res.miss[i]) {
                        tally_add(&t, res.signals[MB_SIG_FILTERED_SMOOTHNESS][i] - exact[i]);
                        t.texels++;
                    }
                for (int p = 0; p < res.stats.pass_count; ++p)
                    t.seconds += res.stats.passes[p].seconds;
                mb_bake_result_free(&res);
            }
            print_row(cases[ci].name, "footprint", counts[k], &t);
            worst[k].max = fmax(worst[k].max, t.max);
        }
        mb_mesh_free(&low), mb_mesh_free(&high);
    }
    printf("\nworst max abs error over the fixtures: 4 x 4 grid %.4f", worst[NCOUNT].max);
    for (int k = 0; k < NCOUNT; ++k)
        printf(", %d: %.4f", counts[k], worst[k].max);
    printf("\n");
    return 0;
}
