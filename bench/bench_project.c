/* bench_project.c - the bake's projection traced ray by ray (rtcIntersect1, what mb_bake does)
 * against streams of a tile row's rays (rtcIntersect1M), and a check that both give the same
 * hits bit for bit.
 *
 * On the sculpt fixture (default 2.1M high-poly triangles, 512², the bake's default tile and
 * search distances) every covered sample position of every tile is projected row by row, once
 * through mb_project_samples (rtcIntersect1 per ray) and once through
 * mb_project_samples_streamed, for each back-face rule (flip, ignore, keep) and with a cage
 * (the low poly pushed out along its welded normals by 2% of its diagonal). Prints a Markdown
 * table of projection rays per CPU second (the rate of one busy core; the machine is shared,
 * compare ratios) and exits 1 unless, for every position, the found flag and every field of the
 * hit are identical between the two.
 *
 * usage: bench_project [--triangles N] [--size N] [--supersample K] [--threads N] [--repeat N]
 */
#include "ao_paths.h"
#include "bake/plan.h"
#include "fixtures/fixtures.h"

#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Every sample position's projection of the map, in tile order, and what it cost. */
typedef struct projection_run {
    mb_surface_hit *hits; /* positions of every tile, tile after tile (tile_w * tile_h * K^2 each) */
    uint8_t *found;
    uint64_t rays, positions;
    double cpu, wall;
} projection_run;

static int project_map(const mb_projector *pr, int streamed, const mb_mesh *low, const mb_raster_bins *bins,
                       int k, int threads, projection_run *out)
{
    const int tiles = bins->tiles_x * bins->tiles_y;
    const size_t tw = (size_t)(bins->tile_size < bins->width ? bins->tile_size : bins->width);
    const size_t th = (size_t)(bins->tile_size < bins->height ? bins->tile_size : bins->height);
    const size_t per_tile = tw * th * (size_t)k * (size_t)k;
    uint64_t rays = 0, positions = 0;
    int failed = 0;
    double t0 = mb_seconds_now(), c0 = bench_cpu_seconds();
#pragma omp parallel num_threads(threads) reduction(+ : rays, positions)
    {
        bench_set_ftz_daz(); /* as the bake's threads run */
        mb_texel_sample *samples = malloc(per_tile * sizeof *samples);
        if (!samples) {
#pragma omp atomic write
            failed = 1;
        }
#pragma omp for schedule(dynamic, 1)
        for (int tile = 0; tile < tiles; ++tile) {
            if (failed)
                continue;
            int x0, y0, w, h;
            mb_raster_tile_stats rs;
            mb_raster_tile(low, bins, tile, k, samples, &rs);
            mb_raster_tile_rect(bins, tile, &x0, &y0, &w, &h);
            const size_t row = (size_t)w * (size_t)k * (size_t)k;
            mb_projection_tally tally = {0, 0, 0, 0};
            for (int y = 0; y < h; ++y) {
                const size_t at = (size_t)tile * per_tile + (size_t)y * row;
                (streamed ? mb_project_samples_streamed : mb_project_samples)(
                    pr, samples + (size_t)y * row, row, out->hits + at, out->found + at, &rays, &tally);
            }
            positions += tally.samples;
        }
        free(samples);
    }
    out->cpu = bench_cpu_seconds() - c0;
    out->wall = mb_seconds_now() - t0;
    out->rays = rays;
    out->positions = positions;
    return !failed;
}

/* Positions whose found flag or hit differs between the two runs (hits compared field by field,
 * as bits; a miss compares only its backfacing flag). */
static size_t count_differences(const projection_run *a, const projection_run *b, size_t n)
{
    size_t differ = 0;
    for (size_t i = 0; i < n; ++i) {
        const mb_surface_hit *x = &a->hits[i], *y = &b->hits[i];
        if (a->found[i] != b->found[i]) {
            differ++;
        } else if (a->found[i]) {
            differ += x->triangle != y->triangle || memcmp(&x->u, &y->u, sizeof x->u) ||
                      memcmp(&x->v, &y->v, sizeof x->v) || memcmp(x->position, y->position, sizeof x->position) ||
                      memcmp(x->shading_normal, y->shading_normal, sizeof x->shading_normal) ||
                      memcmp(x->geometric_normal, y->geometric_normal, sizeof x->geometric_normal) ||
                      memcmp(&x->extent, &y->extent, sizeof x->extent) || x->backfacing != y->backfacing;
        } else {
            differ += x->backfacing != y->backfacing;
        }
    }
    return differ;
}

/* The low poly pushed out along its welded normals by `offset`: a cage that encloses it. */
static mb_result make_cage(const mb_mesh *low, const float *normals, double offset, mb_mesh *cage, mb_error *err)
{
    mb_result r = mb_mesh_copy(low, cage, err);
    if (r != MB_OK)
        return r;
    for (size_t i = 0; i < 3 * low->vertex_count; ++i)
        cage->positions[i] += offset * normals[i];
    return MB_OK;
}

int main(int argc, char **argv)
{
    long triangles = 2100000, size = 512, k = 1, threads = omp_get_num_procs(), repeat = 2;
    for (int i = 1; i + 1 < argc; i += 2) {
        long *dst = !strcmp(argv[i], "--triangles") ? &triangles : !strcmp(argv[i], "--size") ? &size
                  : !strcmp(argv[i], "--supersample") ? &k : !strcmp(argv[i], "--threads") ? &threads
                  : !strcmp(argv[i], "--repeat") ? &repeat : NULL;
        if (!dst) {
            fprintf(stderr, "usage: bench_project [--triangles N] [--size N] [--supersample K] [--threads N] "
                            "[--repeat N]\n");
            return 2;
        }
        *dst = atol(argv[i + 1]);
    }
    if (repeat < 1)
        repeat = 1;
    mb_mesh low = {0}, high = {0}, cage = {0};
    mb_error err = {{0}};
    if (mb_fixture_sculpt((size_t)triangles, &low, &high, &err) != MB_OK) {
        fprintf(stderr, "bench_project: %s\n", err.message);
        return 1;
    }
    mb_scene scene;
    mb_scene_options so = {.threads = (int)threads};
    if (mb_scene_create(&scene, &high, &so, &err) != MB_OK || mb_scene_build(&scene, &err) != MB_OK) {
        fprintf(stderr, "bench_project: scene: %s\n", err.message);
        return 1;
    }
    /* The bake's defaults: 5% of the low poly's diagonal each way, tiles of 64. */
    mb_bake_options o;
    memset(&o, 0, sizeof o);
    o.width = o.height = (int)size;
    mb_bake_stats st;
    if (mb_bake_resolve_options(&o, &st, &err) != MB_OK) {
        fprintf(stderr, "bench_project: %s\n", err.message);
        return 1;
    }
    double lo[3], hi[3];
    const double diag = mb_mesh_bounds(&low, lo, hi);
    st.ray_front = st.ray_back = 0.05 * diag;
    float *normals = malloc(3 * low.vertex_count * sizeof *normals);
    mb_raster_bins bins;
    memset(&bins, 0, sizeof bins);
    if (!normals || mb_mesh_welded_normals(&low, normals, &err) != MB_OK ||
        mb_raster_bins_build(&low, (int)size, (int)size, st.tile_size, &bins, &err) != MB_OK ||
        make_cage(&low, normals, 0.02 * diag, &cage, &err) != MB_OK) {
        fprintf(stderr, "bench_project: %s\n", err.message[0] ? err.message : "out of memory");
        return 1;
    }
    const size_t tw = (size_t)(bins.tile_size < bins.width ? bins.tile_size : bins.width);
    const size_t th = (size_t)(bins.tile_size < bins.height ? bins.tile_size : bins.height);
    const size_t positions = (size_t)bins.tiles_x * (size_t)bins.tiles_y * tw * th * (size_t)(k * k);
    projection_run runs[2];
    for (int m = 0; m < 2; ++m) {
        runs[m].hits = malloc(positions * sizeof *runs[m].hits);
        runs[m].found = malloc(positions);
        if (!runs[m].hits || !runs[m].found) {
            fprintf(stderr, "bench_project: out of memory for %zu positions\n", positions);
            return 1;
        }
    }
    printf("mesh: mb_fixture_sculpt, high %zu triangles, low %zu triangles; %ldx%ld, K = %ld, %ld threads, "
           "tile %d, best of %ld runs\n\n", high.triangle_count, low.triangle_count, size, size, k, threads,
           st.tile_size, repeat);
    printf("| rule | positions | hits | rays | rtcIntersect1 CPU s | Mrays/s per core | streams CPU s | Mrays/s per core | "
           "speed-up of streams | differing hits |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    static const struct { const char *name; mb_backface_mode mode; int cage; } rules[] = {
        {"flip (default)", MB_BACKFACE_FLIP, 0},
        {"ignore", MB_BACKFACE_IGNORE, 0},
        {"keep", MB_BACKFACE_KEEP, 0},
        {"flip, cage", MB_BACKFACE_FLIP, 1},
    };
    int bad = 0;
    for (size_t r = 0; r < sizeof rules / sizeof rules[0]; ++r) {
        double best[2] = {0, 0};
        size_t differ = 0;
        for (long rep = 0; rep < repeat; ++rep)
            for (int m = 0; m < 2; ++m) {
                mb_projector pr = {&scene, &low, normals, rules[r].cage ? &cage : NULL, (float)st.ray_front,
                                   (float)st.ray_back, rules[r].mode, MB_PROJECTION_NEAREST, NULL, 0};
                memset(runs[m].found, 0, positions);
                memset(runs[m].hits, 0xff, positions * sizeof *runs[m].hits);
                if (!project_map(&pr, m == 1, &low, &bins, (int)k, (int)threads, &runs[m])) {
                    fprintf(stderr, "bench_project: out of memory\n");
                    return 1;
                }
                best[m] = rep == 0 ? runs[m].cpu : (runs[m].cpu < best[m] ? runs[m].cpu : best[m]);
                if (m == 1) {
                    differ += count_differences(&runs[0], &runs[1], positions);
                    differ += runs[0].rays != runs[1].rays || runs[0].positions != runs[1].positions;
                }
            }
        bad |= differ != 0;
        const double n = (double)runs[0].rays;
        size_t found = 0;
        for (size_t i = 0; i < positions; ++i)
            found += runs[1].found[i];
        printf("| %s | %llu | %zu | %llu | %.3f | %.2f | %.3f | %.2f | %.2f | %zu%s |\n", rules[r].name,
               (unsigned long long)runs[0].positions, found, (unsigned long long)runs[0].rays, best[0], n / best[0] * 1e-6, best[1], n / best[1] * 1e-6,
               best[0] / best[1], differ, differ ? " MISMATCH" : "");
    }
    printf("\ncheck: %s\n", bad ? "streamed hits DIFFER from single-ray hits" : "every hit identical bit for bit");
    for (int m = 0; m < 2; ++m) {
        free(runs[m].hits);
        free(runs[m].found);
    }
    free(normals);
    mb_raster_bins_free(&bins);
    mb_scene_free(&scene);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
    mb_mesh_free(&cage);
    return bad;
}
