/* bench_passes.c - what each bake pass costs on the demo sculpt: rays and seconds per pass, one
 * bake per signal group (each group runs its pass plus the projection it reads), then all
 * signals in one bake. Prints a Markdown table; not a test.
 *
 * The demo's high poly has neither vertex colours nor materials, so the benchmark gives it
 * synthetic ones (a smooth colour field, three materials by triangle index) and the low poly
 * two materials: what the vertex-color, material and low-material passes cost does not depend
 * on the values.
 *
 * usage: bench_passes [--size N] [--samples S] [--supersample K] [--footprint-samples F] [--threads T]
 *        [--demo DIR] [--only GROUP]   (defaults 1024, 64, 1, the bake's default, 2, fixtures/demo,
 *        every group) */
#include "demo_files.h"
#include "maskbake.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define BIT MB_SIGNAL_BIT

static int parse_int(const char *s, int lo, int hi, int *out)
{
    char *end = NULL;
    long v = strtol(s, &end, 10);
    if (!end || *end || v < lo || v > hi)
        return 0;
    *out = (int)v;
    return 1;
}

static int give_materials(mb_mesh *m, int count)
{
    m->materials = calloc((size_t)count, sizeof *m->materials);
    m->triangle_materials = malloc(m->triangle_count * sizeof *m->triangle_materials);
    if (!m->materials || !m->triangle_materials)
        return 0;
    m->material_count = (size_t)count;
    for (int i = 0; i < count; ++i) {
        m->materials[i].metallic = (float)i / (float)count;
        m->materials[i].roughness = 1.0f - (float)i / (float)count;
    }
    for (size_t t = 0; t < m->triangle_count; ++t)
        m->triangle_materials[t] = (uint32_t)(t % (size_t)count);
    return 1;
}

int main(int argc, char **argv)
{
    int size = 1024, samples = 64, supersample = 1, footprint = MB_FOOTPRINT_SAMPLES_DEFAULT, threads = 2;
    const char *demo = "fixtures/demo", *only = NULL;
    for (int i = 1; i < argc; ++i) {
        int ok = i + 1 < argc;
        if (ok && !strcmp(argv[i], "--size"))
            ok = parse_int(argv[++i], 1, 16384, &size);
        else if (ok && !strcmp(argv[i], "--samples"))
            ok = parse_int(argv[++i], 1, 1 << 20, &samples);
        else if (ok && !strcmp(argv[i], "--supersample"))
            ok = parse_int(argv[++i], 1, 16, &supersample);
        else if (ok && !strcmp(argv[i], "--threads"))
            ok = parse_int(argv[++i], 1, 1024, &threads);
        else if (ok && !strcmp(argv[i], "--footprint-samples"))
            ok = parse_int(argv[++i], 1, MB_FOOTPRINT_SAMPLES_MAX, &footprint);
        else if (ok && !strcmp(argv[i], "--demo"))
            demo = argv[++i];
        else if (ok && !strcmp(argv[i], "--only"))
            only = argv[++i];
        else
            ok = 0;
        if (!ok) {
            fprintf(stderr, "usage: bench_passes [--size N] [--samples S] [--supersample K] [--footprint-samples F] "
                            "[--threads T] [--demo DIR] [--only GROUP]\n");
            return 2;
        }
    }
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    if (bench_load_demo(demo, &low, &high, &err) != MB_OK) {
        fprintf(stderr, "bench_passes: %s\n", err.message);
        return 3;
    }
    high.colors = malloc(4 * high.vertex_count * sizeof(float));
    if (!high.colors || !give_materials(&high, 3) || !give_materials(&low, 2)) {
        fprintf(stderr, "bench_passes: out of memory\n");
        return 1;
    }
    for (size_t v = 0; v < high.vertex_count; ++v)
        for (int c = 0; c < 4; ++c)
            high.colors[4 * v + c] = (float)(0.5 + 0.5 * sin(4.0 * high.positions[3 * v + (size_t)c % 3] + c));

    static const struct { const char *what; mb_signal_set signals; } groups[] = {
        {"ao", BIT(MB_SIG_AO)},
        {"normal", BIT(MB_SIG_NORMAL_X) | BIT(MB_SIG_NORMAL_Y) | BIT(MB_SIG_NORMAL_Z)},
        {"normal-variance", BIT(MB_SIG_NORMAL_VARIANCE) | BIT(MB_SIG_FILTERED_SMOOTHNESS)},
        {"curvature", BIT(MB_SIG_CURVATURE) | BIT(MB_SIG_CAVITY)},
        {"vertex-color", BIT(MB_SIG_VERTEX_COLOR_R) | BIT(MB_SIG_VERTEX_COLOR_G) | BIT(MB_SIG_VERTEX_COLOR_B) |
                             BIT(MB_SIG_VERTEX_COLOR_A)},
        {"material", BIT(MB_SIG_MATERIAL_METALLIC) | BIT(MB_SIG_MATERIAL_ROUGHNESS)},
        {"low-material", BIT(MB_SIG_LOW_MATERIAL_METALLIC) | BIT(MB_SIG_LOW_MATERIAL_ROUGHNESS)},
        {"all signals", MB_SIGNAL_ALL},
    };
    printf("demo %s: %zu high triangles, %zu low triangles; %dx%d, %d samples, supersample %d, footprint %d, "
           "%d threads\n",
           demo, high.triangle_count, low.triangle_count, size, size, samples, supersample, footprint, threads);
    printf("seconds: thread-seconds inside each pass's hooks (summed over threads; prepare included); "
           "bake: wall seconds of the bake stage; scene: wall seconds of the BVH build\n\n");
    printf("| bake | pass | rays | texels | seconds | bake s | scene s |\n");
    printf("|---|---|---:|---:|---:|---:|---:|\n");
    for (size_t g = 0; g < sizeof groups / sizeof groups[0]; ++g) {
        if (only && strcmp(only, groups[g].what))
            continue;
        mb_bake_options o;
        memset(&o, 0, sizeof o);
        o.width = o.height = size;
        o.samples = samples;
        o.supersample = supersample;
        o.footprint_samples = footprint;
        o.threads = threads;
        o.signals_given = 1;
        o.signals = groups[g].signals;
        mb_bake_result res;
        if (mb_bake(&low, &high, &o, &res, &err) != MB_OK) {
            fprintf(stderr, "bench_passes: %s: %s\n", groups[g].what, err.message);
            return 1;
        }
        const mb_bake_stats *st = &res.stats;
        if (st->pass_count == 0)
            printf("| %s | (none) | 0 | 0 | 0 | %.3f | %.3f |\n", groups[g].what, st->seconds_bake,
                   st->seconds_scene_build);
        for (int i = 0; i < st->pass_count; ++i) {
            char bake_s[32] = "", scene_s[32] = "";
            if (i == 0) {
                snprintf(bake_s, sizeof bake_s, "%.3f", st->seconds_bake);
                snprintf(scene_s, sizeof scene_s, "%.3f", st->seconds_scene_build);
            }
            printf("| %s | %s | %llu | %llu | %.3f | %s | %s |\n", i == 0 ? groups[g].what : "", st->passes[i].name,
                   (unsigned long long)st->passes[i].rays, (unsigned long long)st->passes[i].texels,
                   st->passes[i].seconds, bake_s, scene_s);
        }
        fflush(stdout);
        mb_bake_result_free(&res);
    }
    mb_mesh_free(&low);
    mb_mesh_free(&high);
    return 0;
}
