/* bench_denoise.c - what the texel-space denoiser buys: AO error against exact or converged
 * references versus rays and seconds, raw and denoised, on the analytic well and trench
 * (closed-form AO at each texel centre), the sculpt fixture and the demo (converged references:
 * sobol at REF samples with a seed no run uses); with --thickness, thickness's error on a slab
 * (exact), a slab with a rib behind it and the demo. Prints Markdown; asserts nothing.
 *
 * Per run: RMSE over valid texels; p99 of |error| over crevice texels (those whose reference AO
 * is below its 10th percentile), so a filter that wins RMSE by flattening crevices shows it;
 * bias (mean signed error) and, for the well, the bias of the texels within 0.05 r of its axis;
 * seconds (bake + denoise, wall, all cores) and rays.
 *
 * usage: bench_denoise [--quick] [--threads N] [--demo DIR] [--low FILE --high FILE]
 *            [--ao-distance D]
 *   --quick   SIZE 128 (demo 256), REF 2048; default SIZE 256 (demo 512), REF 8192
 *   --size N, --ref N   override them (the demo bakes at 2 N); --only K runs scene K (0-3) alone
 *   --demo    the folder with the demo's low.obj and high.ply (default fixtures/demo)
 *   --low, --high  scene 3 bakes these instead of the demo (e.g. the Suzanne sculpt that
 *             bench/blender_make_suzanne.py makes), named "given"
 *   --ao-distance D  scene 3's AO distance (default: the bake's, 10% of the diagonal)
 *   --thickness  thickness instead of AO: scenes 0 slab (t 0.05, D 0.5), 1 ribbed slab (t 0.02, rib
 *             0.06 over a quarter of the map, D 0.2), 3 the demo (its default D); the crevice column
 *             is then over the thinnest tenth */
#include "fixtures.h"
#include "maskbake.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef enum kind { K_WELL, K_TRENCH, K_SCULPT, K_DEMO, K_SLAB, K_RIB } kind;

#define SLAB_T 0.05 /* the --thickness slab's thickness */

typedef struct scene {
    const char *name;
    kind k;
    int size;
    double ao_distance; /* INFINITY: unlimited (the analytic fixtures); 0: the default */
    mb_signal signal;   /* AO, or thickness */
    double thickness_distance; /* 0: the default */
    mb_mesh low, high;
    double *truth;      /* per texel, NAN where not valid */
} scene;

static double *bake_signal(const scene *s, int samples, uint64_t seed, int denoise, int threads, uint8_t **valid,
                       double *seconds, uint64_t *rays)
{
    mb_bake_options o;
    memset(&o, 0, sizeof o);
    o.width = o.height = s->size;
    o.samples = samples;
    o.seed = seed;
    o.threads = threads;
    o.padding = MB_PADDING_NONE;
    o.ao_distance = s->ao_distance;
    o.denoise = denoise ? MB_DENOISE_ON : MB_DENOISE_OFF;
    o.signals_given = 1;
    o.signals = MB_SIGNAL_BIT(s->signal);
    o.thickness_distance = s->thickness_distance;
    mb_bake_result r;
    mb_error err;
    if (mb_bake(&s->low, &s->high, &o, &r, &err) != MB_OK) {
        fprintf(stderr, "bench_denoise: %s: %s\n", s->name, err.message);
        exit(1);
    }
    const size_t n = (size_t)s->size * (size_t)s->size;
    double *ao = malloc(n * sizeof *ao);
    if (valid)
        *valid = malloc(n);
    for (size_t i = 0; i < n; ++i) {
        ao[i] = r.signals[s->signal][i];
        if (valid)
            (*valid)[i] = r.coverage[i] && !r.miss[i];
    }
    if (seconds)
        *seconds = r.stats.seconds_bake + r.stats.seconds_denoise;
    if (rays)
        *rays = s->signal == MB_SIG_AO ? r.stats.rays_ao : r.stats.rays_thickness;
    mb_bake_result_free(&r);
    return ao;
}

/* Floor point (x, z) under texel centre (u, v), as fixtures.h lays the well and trench out. */
static double analytic(const scene *s, double u, double v, double *axis_distance)
{
    if (s->k == K_SLAB) { /* fixtures.h: the mean capped chord 2t - t^2 / D, over D */
        const double t = SLAB_T, D = s->thickness_distance;
        *axis_distance = INFINITY;
        return (2 * t - t * t / D) / D;
    }
    if (s->k == K_WELL) {
        double x = (u - 0.5) * 1.4, z = (v - 0.5) * 1.4;
        *axis_distance = hypot(x, z);
        return mb_fixture_well_ao(1.0, 1.0, *axis_distance);
    }
    *axis_distance = INFINITY;
    return mb_fixture_trench_ao(1.0, 1.0, (u - 0.5) * 0.9);
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static void truth_of(scene *s, int ref, int threads)
{
    const size_t n = (size_t)s->size * (size_t)s->size;
    uint8_t *valid;
    s->truth = malloc(n * sizeof *s->truth);
    if (s->k == K_WELL || s->k == K_TRENCH || s->k == K_SLAB) {
        double *ao = bake_signal(s, 1, 1, 0, threads, &valid, NULL, NULL);
        free(ao);
        for (int y = 0; y < s->size; ++y)
            for (int x = 0; x < s->size; ++x) {
                size_t i = (size_t)y * (size_t)s->size + (size_t)x;
                double d;
                s->truth[i] = valid[i] ? analytic(s, (x + 0.5) / s->size, (y + 0.5) / s->size, &d) : NAN;
            }
    } else {
        double *a = bake_signal(s, ref, 0x5eed0001u, 0, threads, &valid, NULL, NULL);
        double *b = bake_signal(s, ref, 0x5eed0002u, 0, threads, NULL, NULL, NULL);
        for (size_t i = 0; i < n; ++i)
            s->truth[i] = valid[i] ? 0.5 * (a[i] + b[i]) : NAN;
        free(a);
        free(b);
    }
    free(valid);
}

static void run(const scene *s, int samples, int denoise, int threads)
{
    const size_t n = (size_t)s->size * (size_t)s->size;
    double seconds;
    uint64_t rays;
    double *ao = bake_signal(s, samples, 7, denoise, threads, NULL, &seconds, &rays);
    double *ref_sorted = malloc(n * sizeof *ref_sorted);
    size_t m = 0;
    for (size_t i = 0; i < n; ++i)
        if (!isnan(s->truth[i]))
            ref_sorted[m++] = s->truth[i];
    qsort(ref_sorted, m, sizeof *ref_sorted, cmp_double);
    const double crevice = m ? ref_sorted[m / 10] : 0;
    double *crev = malloc(n * sizeof *crev);
    size_t c = 0;
    double se = 0, bias = 0, centre = 0;
    size_t centre_n = 0;
    for (int y = 0; y < s->size; ++y)
        for (int x = 0; x < s->size; ++x) {
            size_t i = (size_t)y * (size_t)s->size + (size_t)x;
            if (isnan(s->truth[i]))
                continue;
            double e = ao[i] - s->truth[i];
            se += e * e;
            bias += e;
            if (s->truth[i] < crevice)
                crev[c++] = fabs(e);
            double d;
            if (s->k == K_WELL && (analytic(s, (x + 0.5) / s->size, (y + 0.5) / s->size, &d), d < 0.05))
                centre += e, centre_n++;
        }
    qsort(crev, c, sizeof *crev, cmp_double);
    char centre_text[32] = "";
    if (s->k == K_WELL && centre_n)
        snprintf(centre_text, sizeof centre_text, "%+.5f", centre / (double)centre_n);
    printf("| %s | %d | %s | %.5f | %.5f | %+.5f | %s | %.3f | %.1f |\n", s->name, samples, denoise ? "on" : "off",
           sqrt(se / (double)m), c ? crev[(size_t)(0.99 * (double)(c - 1))] : 0.0, bias / (double)m, centre_text,
           seconds, (double)rays / 1e6);
    free(ao);
    free(ref_sorted);
    free(crev);
}

int main(int argc, char **argv)
{
    int quick = 0, thickness = 0, threads = 0, size_given = 0, ref_given = 0, only = -1;
    const char *demo = "fixtures/demo", *low_given = NULL, *high_given = NULL;
    double ao_distance = 0;
    for (int i = 1; i < argc; ++i) {
        if (!strcmp(argv[i], "--quick"))
            quick = 1;
        else if (!strcmp(argv[i], "--thickness"))
            thickness = 1;
        else if (!strcmp(argv[i], "--threads") && i + 1 < argc)
            threads = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--size") && i + 1 < argc)
            size_given = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--ref") && i + 1 < argc)
            ref_given = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--only") && i + 1 < argc)
            only = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--demo") && i + 1 < argc)
            demo = argv[++i];
        else if (!strcmp(argv[i], "--low") && i + 1 < argc)
            low_given = argv[++i];
        else if (!strcmp(argv[i], "--high") && i + 1 < argc)
            high_given = argv[++i];
        else if (!strcmp(argv[i], "--ao-distance") && i + 1 < argc)
            ao_distance = atof(argv[++i]);
        else {
            fprintf(stderr, "usage: bench_denoise [--quick] [--size N] [--ref N] [--only K] [--threads N] [--demo DIR] "
                            "[--low FILE --high FILE] [--ao-distance D] [--thickness]\n");
            return 2;
        }
    }
    const int size = size_given > 0 ? size_given : quick ? 128 : 256;
    const int ref = ref_given > 0 ? ref_given : quick ? 2048 : 8192;
    const mb_signal signal = thickness ? MB_SIG_THICKNESS : MB_SIG_AO;
    scene scenes[4] = {
        {thickness ? "slab" : "well", thickness ? K_SLAB : K_WELL, size, INFINITY, signal, thickness ? 0.5 : 0, {0}, {0}, NULL},
        {thickness ? "rib" : "trench", thickness ? K_RIB : K_TRENCH, size, INFINITY, signal, thickness ? 0.2 : 0, {0}, {0},
         NULL},
        {"sculpt", K_SCULPT, size, 0, signal, 0, {0}, {0}, NULL},
        {low_given ? "given" : "demo", K_DEMO, 2 * size, ao_distance, signal, 0, {0}, {0}, NULL},
    };
    mb_error err;
    if (thickness ? mb_fixture_slab(SLAB_T, &scenes[0].low, &scenes[0].high, &err) != MB_OK ||
                        mb_fixture_ribbed_slab(0.02, 0.06, -0.125, 0.125, &scenes[1].low, &scenes[1].high, &err) !=
                            MB_OK
                  : mb_fixture_well(1.0, 1.0, 128, &scenes[0].low, &scenes[0].high, &err) != MB_OK ||
                        mb_fixture_trench(1.0, 1.0, 200.0, &scenes[1].low, &scenes[1].high, &err) != MB_OK ||
                        mb_fixture_sculpt(200000, &scenes[2].low, &scenes[2].high, &err) != MB_OK) {
        fprintf(stderr, "bench_denoise: %s\n", err.message);
        return 1;
    }
    char low[1024], high[1024];
    if (!low_given != !high_given) {
        fprintf(stderr, "bench_denoise: --low and --high go together\n");
        return 2;
    }
    snprintf(low, sizeof low, "%s", low_given ? low_given : "");
    snprintf(high, sizeof high, "%s", high_given ? high_given : "");
    if (!low_given) {
        snprintf(low, sizeof low, "%s/low.obj", demo);
        snprintf(high, sizeof high, "%s/high.ply", demo);
    }
    mb_load_options lo = {.require_uvs = 1}, ho = {.skip_uvs = 1};
    if (mb_mesh_load(low, &lo, &scenes[3].low, &err) != MB_OK || mb_mesh_load(high, &ho, &scenes[3].high, &err) != MB_OK) {
        fprintf(stderr, "bench_denoise: %s\n", err.message);
        return 1;
    }
    printf("| scene | rays/texel | denoise | RMSE | crevice p99 | bias | well-centre bias | seconds | Mrays |\n");
    printf("|---|---:|---|---:|---:|---:|---|---:|---:|\n");
    static const int raw[] = {16, 32, 64, 256}, den[] = {8, 16, 32, 64};
    for (int k = 0; k < 4; ++k) {
        scene *s = &scenes[k];
        if ((only >= 0 && k != only) || (thickness && s->k == K_SCULPT))
            continue;
        truth_of(s, ref, threads);
        for (size_t i = 0; i < sizeof raw / sizeof raw[0]; ++i)
            run(s, raw[i], 0, threads);
        for (size_t i = 0; i < sizeof den / sizeof den[0]; ++i)
            run(s, den[i], 1, threads);
        fflush(stdout);
        free(s->truth);
        mb_mesh_free(&s->low);
        mb_mesh_free(&s->high);
    }
    return 0;
}
