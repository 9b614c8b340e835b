/* bench_accuracy.c - what accuracy costs in time: AO error against exact or converged references
 * versus bake seconds and rays, per sampler, sample count, supersampling and adaptive target,
 * plus the price of the other knobs (AO distance, projection search distances, robust or fast
 * BVH). Prints figures; asserts nothing about them.
 *
 * Fixtures (all baked at SIZE x SIZE, no padding, a fixed seed, all cores):
 * - well (r = 1, h = 1, 128 segments), trench (w = 1, h = 1, L = 200), wall (H = 1, floor
 *   from a = 0.05 to 2.05), unlimited AO distance: compared with the closed-form AO at the
 *   texel centre (fixtures.h's UV -> position maps, checked against the low poly's corners);
 * - sculpt (mb_fixture_sculpt, 200k triangles, default AO distance): compared with a converged
 *   reference, the mean of two sobol bakes of REF samples with seeds independent of the runs.
 *   Half their difference estimates the reference's own RMSE, which is printed: it inflates
 *   the measured RMSE by under 5% at the largest sweep count.
 * Supersampled bakes estimate the mean AO over the texel's footprint, a different quantity from
 * the centre value; they are also compared with a footprint reference (analytic: the mean over
 * 8 x 8 points of the texel; sculpt: two 4 x 4-supersampled bakes), column rmse_footprint.
 *
 * Per run: RMSE, p99 and max |error|, bias (mean signed error), bake seconds (stats.seconds_bake:
 * rasterization, projection and AO), AO rays, Mrays/s; for adaptive runs also the fraction of
 * texels within their own reported half-width and within the target.
 *
 * usage: bench_accuracy [--quick] [--out DIR] [--seed N] [--threads N] [--repeat N]
 *   --quick    SIZE 48, samples 16/64/256/1024, REF 4096, adaptive 0.1..0.005 (5 targets; under a
 *              minute)
 *   default    SIZE 64, samples 16..4096 (powers of 2), REF 16384, adaptive 0.1..0.0022 (12)
 *   --out DIR  writes DIR/accuracy.csv and DIR/accuracy_knobs.csv (default bench-results)
 *   --repeat N bake each point N times and keep the fastest (the bits are identical)
 * stdout is Markdown (tables docs/benchmarks.md can embed); progress goes to stderr. bench/accuracy.gp plots
 * the CSV (`bash scripts/bench.sh --only bench_accuracy [--quick]` runs both). */
#define _GNU_SOURCE /* sched_getaffinity, for the same CPU count `nproc` prints */
#include "bake/ao.h"
#include "bake/sampler.h"
#include "bake/scene.h"
#include "fixtures.h"
#include "maskbake.h"
#include "core/files.h"

#include <errno.h>
#include <math.h>
#include <omp.h>
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#if defined(__SSE2__) || defined(__x86_64__)
#include <pmmintrin.h>
#include <xmmintrin.h>
#endif

#define SCULPT_TRIANGLES 200000
enum { FIXTURES = 4, MAX_RUNS = 128, KNOBS = 16 };
#define FOOTPRINT_GRID 8
#define ADAPTIVE_SAMPLES_MIN 16 /* the bake's default; bake_spec leaves it unset */

/* ---------------------------------------------------------------- fixtures and references */

typedef enum fixture_kind { FIX_WELL, FIX_TRENCH, FIX_WALL, FIX_SCULPT } fixture_kind;

typedef struct fixture {
    const char *name;
    fixture_kind kind;
    double p[3];        /* well: r, h, segments; trench: w, h, L; wall: H, a0, a1 */
    double ao_distance; /* INFINITY for the analytic fixtures, 0 (the default) for the sculpt */
    mb_mesh low, high;
    /* Truth per texel (NAN where not valid): the centre value and the footprint mean. */
    double *centre, *footprint;
    double ref_rmse[2]; /* sculpt: estimated RMSE of the two references (0 when exact) */
} fixture;

/* Floor position (x, z) of the low poly's point at (u, v), as fixtures.h documents it. */
static void fixture_floor_xz(const fixture *f, double u, double v, double *x, double *z)
{
    *x = *z = 0;
    switch (f->kind) {
    case FIX_WELL: {
        double s = 0.7 * f->p[0];
        *x = (u - 0.5) * 2.0 * s;
        *z = (v - 0.5) * 2.0 * s;
        break;
    }
    case FIX_TRENCH:
        *x = (u - 0.5) * 0.9 * f->p[0];
        *z = (v - 0.5) * 2.0 * f->p[0];
        break;
    case FIX_WALL:
        *x = f->p[1] + u * (f->p[2] - f->p[1]);
        *z = (v - 0.5) * 2.0 * f->p[0];
        break;
    case FIX_SCULPT:
        break;
    }
}

/* Exact AO (cosine-weighted open fraction, infinite distance) at the floor point under (u, v). */
static double fixture_exact(const fixture *f, double u, double v)
{
    double x, z;
    fixture_floor_xz(f, u, v, &x, &z);
    switch (f->kind) {
    case FIX_WELL:
        return mb_fixture_well_ao(f->p[0], f->p[1], hypot(x, z));
    case FIX_TRENCH:
        return mb_fixture_trench_ao(f->p[0], f->p[1], x);
    case FIX_WALL:
        return mb_fixture_wall_ao(f->p[0], x);
    case FIX_SCULPT:
        break;
    }
    return NAN;
}

static mb_result fixture_build(fixture *f, mb_error *err)
{
    switch (f->kind) {
    case FIX_WELL:
        return mb_fixture_well(f->p[0], f->p[1], (int)f->p[2], &f->low, &f->high, err);
    case FIX_TRENCH:
        return mb_fixture_trench(f->p[0], f->p[1], f->p[2], &f->low, &f->high, err);
    case FIX_WALL:
        return mb_fixture_wall(f->p[0], f->p[1], f->p[2], &f->low, &f->high, err);
    case FIX_SCULPT:
        return mb_fixture_sculpt(SCULPT_TRIANGLES, &f->low, &f->high, err);
    }
    return mb_error_set(err, MB_ERR_USAGE, "unknown fixture");
}

/* The reference is only as good as the UV -> position map: check it on every low-poly corner,
 * so a change in a fixture's layout stops the benchmark instead of skewing its figures. */
static mb_result fixture_check_uv_map(const fixture *f, mb_error *err)
{
    const mb_mesh *m = &f->low;
    for (size_t c = 0; f->kind != FIX_SCULPT && c < 3 * m->triangle_count; ++c) {
        const double *pos = m->positions + 3 * (size_t)m->indices[c];
        double x, z;
        fixture_floor_xz(f, m->uvs[2 * c], m->uvs[2 * c + 1], &x, &z);
        if (fabs(x - pos[0]) > 1e-5 || fabs(z - pos[2]) > 1e-5)
            return mb_error_set(err, MB_ERR_FAILED,
                                "fixture %s: corner %zu at (%g, %g) but its UV maps to (%g, %g): "
                                "fixtures.h's UV layout changed",
                                f->name, c, pos[0], pos[2], x, z);
    }
    return MB_OK;
}

/* ---------------------------------------------------------------- bakes */

typedef struct bench_settings {
    int size, threads, repeat;
    uint64_t seed;
} bench_settings;

/* One bake configuration. */
typedef struct bake_spec {
    mb_sampler_kind sampler;
    int supersample, samples;  /* samples unused when ao_error > 0 */
    double ao_error;           /* > 0: adaptive, samples_min 16, samples_max below */
    int samples_max;
    double ao_distance, ray_distance; /* 0: the fixture's own / the default */
} bake_spec;

/* What a bake left for the comparison. */
typedef struct bake_output {
    float *ao, *half_width;    /* half_width NULL unless adaptive */
    float *rays;               /* rays per texel, NULL unless adaptive */
    uint8_t *valid;
    mb_bake_stats stats;       /* seconds_bake is the fastest of the repeats */
} bake_output;

static void bake_output_free(bake_output *b)
{
    free(b->ao);
    free(b->half_width);
    free(b->rays);
    free(b->valid);
    memset(b, 0, sizeof *b);
}

static mb_result bake_fixture(const fixture *f, const bake_spec *spec, uint64_t seed, const bench_settings *bs,
                              bake_output *out, mb_error *err)
{
    memset(out, 0, sizeof *out);
    mb_bake_options o;
    memset(&o, 0, sizeof o);
    o.width = o.height = bs->size;
    o.samples = spec->ao_error > 0 ? 0 : spec->samples;
    o.sampler = spec->sampler;
    o.supersample = spec->supersample;
    o.ao_error = spec->ao_error;
    o.samples_max = spec->ao_error > 0 ? spec->samples_max : 0;
    o.ao_distance = spec->ao_distance > 0 ? spec->ao_distance : f->ao_distance;
    o.ray_front = o.ray_back = spec->ray_distance;
    o.padding = MB_PADDING_NONE;
    o.seed = seed;
    o.threads = bs->threads;
    double best = INFINITY;
    const size_t n = (size_t)bs->size * (size_t)bs->size;
    for (int rep = 0; rep < bs->repeat; ++rep) {
        mb_bake_result res;
        mb_result r = mb_bake(&f->low, &f->high, &o, &res, err);
        if (r != MB_OK)
            return r;
        best = fmin(best, res.stats.seconds_bake);
        if (rep + 1 < bs->repeat) {
            mb_bake_result_free(&res);
            continue;
        }
        out->stats = res.stats;
        out->stats.seconds_bake = best;
        out->ao = malloc(n * sizeof *out->ao);
        out->valid = malloc(n);
        out->half_width = res.ao_error ? malloc(n * sizeof *out->half_width) : NULL;
        out->rays = res.ao_rays ? malloc(n * sizeof *out->rays) : NULL;
        if (!out->ao || !out->valid || (res.ao_error && !out->half_width) || (res.ao_rays && !out->rays) ||
            !res.signals[MB_SIG_AO]) {
            mb_bake_result_free(&res);
            bake_output_free(out);
            return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory (or no AO plane)", f->name);
        }
        memcpy(out->ao, res.signals[MB_SIG_AO], n * sizeof *out->ao);
        if (res.ao_error)
            memcpy(out->half_width, res.ao_error, n * sizeof *out->half_width);
        if (res.ao_rays)
            memcpy(out->rays, res.ao_rays, n * sizeof *out->rays);
        for (size_t i = 0; i < n; ++i)
            out->valid[i] = res.coverage[i] && !res.miss[i];
        mb_bake_result_free(&res);
    }
    return MB_OK;
}

/* The truth planes. Analytic fixtures: exact centre values and 8 x 8 footprint means. The
 * sculpt: the mean of two sobol bakes with seeds no run uses (ss 1 for the centre, ss 4 for
 * the footprint); each plane's RMSE is estimated as rms(a - b) / 2 (a and b independent). */
static mb_result fixture_truth(fixture *f, const bench_settings *bs, int ref_samples, mb_error *err)
{
    const int S = bs->size;
    const size_t n = (size_t)S * S;
    f->centre = malloc(n * sizeof *f->centre);
    f->footprint = malloc(n * sizeof *f->footprint);
    if (!f->centre || !f->footprint)
        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory", f->name);
    if (f->kind != FIX_SCULPT) {
        for (int j = 0; j < S; ++j)
            for (int i = 0; i < S; ++i) {
                double sum = 0;
                for (int b = 0; b < FOOTPRINT_GRID; ++b)
                    for (int a = 0; a < FOOTPRINT_GRID; ++a)
                        sum += fixture_exact(f, (i + (a + 0.5) / FOOTPRINT_GRID) / S, (j + (b + 0.5) / FOOTPRINT_GRID) / S);
                f->centre[(size_t)j * S + i] = fixture_exact(f, (i + 0.5) / S, (j + 0.5) / S);
                f->footprint[(size_t)j * S + i] = sum / (FOOTPRINT_GRID * FOOTPRINT_GRID);
            }
        f->ref_rmse[0] = f->ref_rmse[1] = 0;
        return MB_OK;
    }
    bench_settings once = *bs;
    once.repeat = 1;
    for (int kind = 0; kind < 2; ++kind) {
        double *plane = kind ? f->footprint : f->centre;
        bake_spec spec = {MB_SAMPLER_SOBOL, kind ? 4 : 1, ref_samples, 0, 0, 0, 0};
        bake_output a, b;
        fprintf(stderr, "bench_accuracy: sculpt %s reference, 2 x %d samples, supersample %d...\n",
                kind ? "footprint" : "centre", ref_samples, spec.supersample);
        mb_result r = bake_fixture(f, &spec, bs->seed ^ 0x5bd1e995u ^ (uint64_t)kind << 40, &once, &a, err);
        if (r != MB_OK)
            return r;
        if ((r = bake_fixture(f, &spec, bs->seed ^ 0xc2b2ae35u ^ (uint64_t)kind << 40, &once, &b, err)) != MB_OK) {
            bake_output_free(&a);
            return r;
        }
        double d2 = 0;
        size_t m = 0;
        for (size_t i = 0; i < n; ++i) {
            if (!a.valid[i] || !b.valid[i]) {
                plane[i] = NAN;
                continue;
            }
            double d = (double)a.ao[i] - b.ao[i];
            plane[i] = 0.5 * ((double)a.ao[i] + b.ao[i]);
            d2 += d * d;
            ++m;
        }
        f->ref_rmse[kind] = m ? 0.5 * sqrt(d2 / m) : NAN;
        bake_output_free(&a);
        bake_output_free(&b);
    }
    return MB_OK;
}

/* ---------------------------------------------------------------- errors */

typedef struct run_result {
    const char *role;      /* sweep, supersample, adaptive, floor */
    bake_spec spec;
    uint64_t texels, rays;
    int threads;
    double seconds, mrays;
    double rmse, p99, max, bias;  /* against the centre truth */
    double rmse_footprint;        /* against the footprint truth */
    double within_half, within_target; /* adaptive: fractions of texels; NAN otherwise */
    double rays_p50, rays_p99, rays_max; /* adaptive: rays per compared texel; NAN otherwise */
    double share_min;             /* adaptive: fraction of compared texels stopped at samples_min */
    double sys_ms, sys_se;        /* floor: two-seed mean square of the systematic error */
} run_result;

static int compare_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Fills the error figures of r from a bake against the fixture's truths. */
static mb_result measure(const fixture *f, const bake_output *b, const bench_settings *bs, run_result *r,
                         mb_error *err)
{
    const size_t n = (size_t)bs->size * (size_t)bs->size;
    double *abs_err = malloc(n * sizeof *abs_err);
    if (!abs_err)
        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory", f->name);
    double sum = 0, sum2 = 0, fp2 = 0, mx = 0;
    size_t m = 0, mf = 0, half = 0, target = 0;
    for (size_t i = 0; i < n; ++i) {
        if (!b->valid[i])
            continue;
        if (!isnan(f->footprint[i])) {
            double e = (double)b->ao[i] - f->footprint[i];
            fp2 += e * e;
            ++mf;
        }
        if (isnan(f->centre[i]))
            continue;
        double e = (double)b->ao[i] - f->centre[i];
        sum += e;
        sum2 += e * e;
        mx = fmax(mx, fabs(e));
        abs_err[m++] = fabs(e);
        if (b->half_width) {
            half += fabs(e) <= b->half_width[i];
            target += fabs(e) <= r->spec.ao_error;
        }
    }
    r->texels = m;
    r->rays = b->stats.rays_ao;
    r->threads = b->stats.threads;
    r->seconds = b->stats.seconds_bake;
    r->mrays = r->seconds > 0 ? (double)r->rays / r->seconds * 1e-6 : 0;
    r->rmse = m ? sqrt(sum2 / m) : NAN;
    r->bias = m ? sum / m : NAN;
    r->max = mx;
    r->rmse_footprint = mf ? sqrt(fp2 / mf) : NAN;
    r->within_half = b->half_width && m ? (double)half / m : NAN;
    r->within_target = b->half_width && m ? (double)target / m : NAN;
    r->sys_ms = r->sys_se = NAN;
    r->rays_p50 = r->rays_p99 = r->rays_max = r->share_min = NAN;
    if (m) {
        qsort(abs_err, m, sizeof *abs_err, compare_double);
        size_t k = (size_t)ceil(0.99 * (double)m);
        r->p99 = abs_err[k ? k - 1 : 0];
    }
    if (b->rays && m) {
        size_t k = 0, at_min = 0;
        for (size_t i = 0; i < n; ++i)
            if (b->valid[i] && !isnan(f->centre[i])) {
                abs_err[k++] = b->rays[i];
                at_min += b->rays[i] <= ADAPTIVE_SAMPLES_MIN;
            }
        qsort(abs_err, k, sizeof *abs_err, compare_double);
        r->rays_p50 = abs_err[(k - 1) / 2];
        r->rays_p99 = abs_err[(size_t)ceil(0.99 * (double)k) - 1];
        r->rays_max = abs_err[k - 1];
        r->share_min = (double)at_min / k;
    }
    free(abs_err);
    return MB_OK;
}

static mb_result run_point(const fixture *f, const char *role, const bake_spec *spec, const bench_settings *bs,
                           run_result *r, bake_output *keep, mb_error *err)
{
    bake_output b;
    memset(r, 0, sizeof *r);
    r->role = role;
    r->spec = *spec;
    mb_result res = bake_fixture(f, spec, bs->seed, bs, &b, err);
    if (res != MB_OK)
        return res;
    res = measure(f, &b, bs, r, err);
    if (keep && res == MB_OK)
        *keep = b;
    else
        bake_output_free(&b);
    return res;
}

/* Systematic RMSE from two independent seeds: e1 = s + n1, e2 = s + n2 with independent
 * zero-mean noise, so mean(e1 e2) estimates mean(s^2) without any noise model. */
static mb_result cross_seed(const fixture *f, const bake_spec *spec, const bake_output *first,
                            const bench_settings *bs, run_result *r, mb_error *err)
{
    bench_settings once = *bs;
    once.repeat = 1;
    bake_output second;
    mb_result res = bake_fixture(f, spec, bs->seed ^ 0x9e3779b97f4a7c15ull, &once, &second, err);
    if (res != MB_OK)
        return res;
    const size_t n = (size_t)bs->size * (size_t)bs->size;
    double s = 0, s2 = 0;
    size_t m = 0;
    for (size_t i = 0; i < n; ++i)
        if (first->valid[i] && second.valid[i] && !isnan(f->centre[i])) {
            double p = ((double)first->ao[i] - f->centre[i]) * ((double)second.ao[i] - f->centre[i]);
            s += p;
            s2 += p * p;
            ++m;
        }
    r->sys_ms = m ? s / m : 0;
    r->sys_se = m > 1 ? sqrt(fmax(0, s2 / m - r->sys_ms * r->sys_ms) / (double)(m - 1)) : 0;
    bake_output_free(&second);
    return MB_OK;
}

/* ---------------------------------------------------------------- the other knobs */

typedef struct knob_result {
    const char *knob;
    char value[48];
    double build_seconds, seconds, mrays, mean_ao, mean_abs_diff;
    uint64_t rays, projection_rays, miss_texels;
} knob_result;

/* One sculpt bake (sobol, `samples`) with a changed AO or projection distance: seconds, rays,
 * misses, and the mean |AO difference| from the default bake `base` where both are valid. */
static mb_result knob_bake(const fixture *f, const char *knob, const char *value, double ao_distance,
                           double ray_distance, int samples, const bench_settings *bs, const bake_output *base,
                           knob_result *k, mb_error *err)
{
    bake_spec spec = {MB_SAMPLER_SOBOL, 1, samples, 0, 0, ao_distance, ray_distance};
    bake_output b;
    mb_result r = bake_fixture(f, &spec, bs->seed, bs, &b, err);
    if (r != MB_OK)
        return r;
    memset(k, 0, sizeof *k);
    k->knob = knob;
    snprintf(k->value, sizeof k->value, "%s", value);
    k->build_seconds = b.stats.seconds_scene_build;
    k->seconds = b.stats.seconds_bake;
    k->rays = b.stats.rays_ao;
    k->projection_rays = b.stats.rays_projection;
    k->miss_texels = b.stats.miss_texels;
    k->mrays = k->seconds > 0 ? (double)(k->rays + k->projection_rays) / k->seconds * 1e-6 : 0;
    const size_t n = (size_t)bs->size * (size_t)bs->size;
    double sum = 0, diff = 0;
    size_t m = 0, md = 0;
    for (size_t i = 0; i < n; ++i) {
        if (!b.valid[i])
            continue;
        sum += b.ao[i];
        ++m;
        if (base && base->valid[i]) {
            diff += fabs((double)b.ao[i] - base->ao[i]);
            ++md;
        }
    }
    k->mean_ao = m ? sum / m : NAN;
    k->mean_abs_diff = md ? diff / md : NAN;
    bake_output_free(&b);
    return MB_OK;
}

/* Robust against fast BVH on the sculpt's high poly: scene build seconds, then the same AO rays
 * (sobol, `samples` per point, the default AO distance) from `points` surface points spread
 * over the triangles, through mb_ao_trace. Fills two results and the per-point mean |difference|
 * of the open fraction (rays that leak through shared edges in the fast scene show up there). */
static mb_result bvh_pair(const fixture *f, int points, int samples, const bench_settings *bs, knob_result out[2],
                          mb_error *err)
{
    const mb_mesh *high = &f->high;
    uint32_t *open[2] = {malloc((size_t)points * sizeof(uint32_t)), malloc((size_t)points * sizeof(uint32_t))};
    if (!open[0] || !open[1]) {
        free(open[0]);
        free(open[1]);
        return mb_error_set(err, MB_ERR_NOMEM, "bvh: out of memory");
    }
    double lo[3], hi[3];
    const float distance = (float)(0.1 * mb_mesh_bounds(high, lo, hi)); /* the bake's default */
    const int threads = bs->threads > 0 ? bs->threads : omp_get_num_procs();
    mb_result r = MB_OK;
    for (int fast = 0; fast < 2 && r == MB_OK; ++fast) {
        mb_scene scene;
        memset(&scene, 0, sizeof scene);
        mb_scene_options so = {.threads = threads, .bvh = fast};
        double t0 = mb_seconds_now();
        if ((r = mb_scene_create(&scene, high, &so, err)) != MB_OK || (r = mb_scene_build(&scene, err)) != MB_OK) {
            mb_scene_free(&scene);
            break;
        }
        double build = mb_seconds_now() - t0;
        mb_sampler sampler;
        mb_sampler_init(&sampler, MB_SAMPLER_SOBOL, bs->seed);
        mb_ao_tracer tracer = {&scene, &sampler, distance};
        uint64_t total_open = 0;
        t0 = mb_seconds_now();
#pragma omp parallel num_threads(threads) reduction(+ : total_open)
        {
#if defined(__SSE2__) || defined(__x86_64__)
            unsigned int csr = _mm_getcsr();
            _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
            _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
#endif
#pragma omp for schedule(dynamic, 64)
            for (int p = 0; p < points; ++p) {
                uint32_t tri = (uint32_t)((uint64_t)p * high->triangle_count / (uint64_t)points);
                mb_surface_hit hit;
                mb_surface_hit_from_triangle(&scene, tri, 1.0f / 3, 1.0f / 3, &hit);
                open[fast][p] = mb_ao_trace(&tracer, &hit, (uint64_t)p, 0, (uint32_t)samples, (uint32_t)samples);
                total_open += open[fast][p];
            }
#if defined(__SSE2__) || defined(__x86_64__)
            _mm_setcsr(csr);
#endif
        }
        double trace = mb_seconds_now() - t0;
        knob_result *k = &out[fast];
        memset(k, 0, sizeof *k);
        k->knob = "bvh";
        snprintf(k->value, sizeof k->value, "%s", fast ? "fast (not robust, quality high)" : "robust (default)");
        k->build_seconds = build;
        k->seconds = trace;
        k->rays = (uint64_t)points * (uint64_t)samples;
        k->mrays = trace > 0 ? (double)k->rays / trace * 1e-6 : 0;
        k->mean_ao = (double)total_open / (double)k->rays;
        if (scene.device_error[0])
            r = mb_error_set(err, MB_ERR_FAILED, "embree: %s", scene.device_error);
        mb_scene_free(&scene);
    }
    if (r == MB_OK) {
        double diff = 0;
        for (int p = 0; p < points; ++p)
            diff += fabs((double)open[0][p] - (double)open[1][p]) / samples;
        out[0].mean_abs_diff = 0;
        out[1].mean_abs_diff = diff / points;
    }
    free(open[0]);
    free(open[1]);
    return r;
}

/* ---------------------------------------------------------------- output */

static void machine_line(char *buf, size_t size)
{
    char model[256] = "unknown CPU";
    FILE *f = fopen("/proc/cpuinfo", "r");
    if (f) {
        char line[512];
        while (fgets(line, sizeof line, f))
            if (!strncmp(line, "model name", 10)) {
                char *colon = strchr(line, ':');
                if (colon) {
                    colon += 1 + (colon[1] == ' ');
                    colon[strcspn(colon, "\n")] = 0;
                    snprintf(model, sizeof model, "%s", colon);
                }
                break;
            }
        fclose(f);
    }
    cpu_set_t set;
    int cpus = sched_getaffinity(0, sizeof set, &set) == 0 ? CPU_COUNT(&set) : 0;
    snprintf(buf, size, "%s, nproc %d", model, cpus);
}

/* A CSV written under a temporary name and renamed when complete. */
typedef struct csv_file {
    FILE *f;
    char tmp[4096];
    const char *path;
} csv_file;

static mb_result csv_open(csv_file *c, const char *path, const char *header, mb_error *err)
{
    c->path = path;
    if (!(c->f = mb_temp_fopen(path, c->tmp, sizeof c->tmp, err)))
        return MB_ERR_OUTPUT;
    fputs(header, c->f);
    return MB_OK;
}

static mb_result csv_close(csv_file *c, mb_error *err)
{
    int bad = ferror(c->f);
    if (fclose(c->f) != 0 || bad) {
        remove(c->tmp);
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: write failed", c->path);
    }
    return mb_commit_file(c->tmp, c->path, err);
}

static void csv_run(FILE *f, const fixture *fx, const run_result *r, const bench_settings *bs)
{
    fprintf(f, "%s,%s,%s,%d,%d,%.4g,%d,%llu,%d,%llu,%llu,%.2f,%.6f,%.3f,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n",
            fx->name, r->role, mb_sampler_name(r->spec.sampler), r->spec.supersample,
            r->spec.ao_error > 0 ? 0 : r->spec.samples, r->spec.ao_error, bs->size, (unsigned long long)bs->seed,
            r->threads, (unsigned long long)r->texels, (unsigned long long)r->rays,
            r->texels ? (double)r->rays / (double)r->texels : 0, r->seconds, r->mrays, r->rmse, r->p99, r->max,
            r->bias, r->rmse_footprint, r->within_half, r->within_target, r->sys_ms, r->sys_se, r->rays_p50,
            r->rays_p99, r->rays_max, r->share_min);
}

static mb_result write_run_csv(const char *path, const fixture *fixtures, const run_result *const *runs,
                               const int *run_counts, const bench_settings *bs, mb_error *err)
{
    csv_file c;
    mb_result r = csv_open(&c, path,
                           "fixture,role,sampler,supersample,samples,ao_error,size,seed,threads,texels,rays,"
                           "rays_per_texel,seconds,mrays_per_s,rmse,p99,max,bias,rmse_footprint,within_half_width,"
                           "within_target,systematic_ms,systematic_ms_se,rays_p50,rays_p99,rays_max,share_at_samples_min\n",
                           err);
    if (r != MB_OK)
        return r;
    for (int k = 0; k < FIXTURES; ++k)
        for (int i = 0; i < run_counts[k]; ++i)
            csv_run(c.f, &fixtures[k], &runs[k][i], bs);
    return csv_close(&c, err);
}

static mb_result write_knob_csv(const char *path, const knob_result *knobs, int count, mb_error *err)
{
    csv_file c;
    mb_result r = csv_open(&c, path,
                           "knob,value,build_seconds,seconds,rays,projection_rays,mrays_per_s,miss_texels,mean_ao,"
                           "mean_abs_diff\n",
                           err);
    if (r != MB_OK)
        return r;
    for (const knob_result *k = knobs; k < knobs + count; ++k)
        fprintf(c.f, "%s,%s,%.4f,%.4f,%llu,%llu,%.3f,%llu,%.6f,%.6f\n", k->knob, k->value, k->build_seconds,
                k->seconds, (unsigned long long)k->rays, (unsigned long long)k->projection_rays, k->mrays,
                (unsigned long long)k->miss_texels, k->mean_ao, k->mean_abs_diff);
    return csv_close(&c, err);
}

/* Least-squares slope of log RMSE against log samples over a fixture's sweep runs of a sampler. */
static int convergence_slope(const run_result *runs, int count, mb_sampler_kind kind, double *slope)
{
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int n = 0;
    for (int i = 0; i < count; ++i) {
        const run_result *r = &runs[i];
        if (strcmp(r->role, "sweep") || r->spec.sampler != kind || !(r->rmse > 0))
            continue;
        double x = log((double)r->spec.samples), y = log(r->rmse);
        sx += x, sy += y, sxx += x * x, sxy += x * y;
        ++n;
    }
    if (n < 2 || n * sxx - sx * sx <= 0)
        return 0;
    *slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    return n;
}

static const run_result *find_run(const run_result *runs, int count, const char *role, mb_sampler_kind kind,
                                  int ss, int samples)
{
    for (int i = 0; i < count; ++i)
        if (!strcmp(runs[i].role, role) && runs[i].spec.sampler == kind && runs[i].spec.supersample == ss &&
            runs[i].spec.samples == samples)
            return &runs[i];
    return NULL;
}

/* Rays per texel uniform `kind` needs for a given RMSE, interpolated log-log on the sweep. */
static double rays_for_rmse(const run_result *runs, int count, mb_sampler_kind kind, double rmse)
{
    const run_result *prev = NULL; /* sweep runs are stored in increasing sample order */
    for (int i = 0; i < count; ++i) {
        const run_result *r = &runs[i];
        if (strcmp(r->role, "sweep") || r->spec.sampler != kind)
            continue;
        if (prev && prev->rmse >= rmse && r->rmse <= rmse) {
            double t = (log(rmse) - log(prev->rmse)) / (log(r->rmse) - log(prev->rmse));
            return exp(log((double)prev->spec.samples) + t * log((double)r->spec.samples / prev->spec.samples));
        }
        prev = r;
    }
    return NAN;
}

/* Rays per texel the adaptive runs need for a given RMSE, interpolated log-log between the two
 * targets whose RMSEs bracket it (runs in decreasing target order: rising rays). */
static double adaptive_rays_for_rmse(const run_result *runs, int count, double rmse)
{
    const run_result *prev = NULL;
    for (int i = 0; i < count; ++i) {
        const run_result *r = &runs[i];
        if (strcmp(r->role, "adaptive"))
            continue;
        if (prev && prev->rmse >= rmse && r->rmse <= rmse) {
            double t = (log(rmse) - log(prev->rmse)) / (log(r->rmse) - log(prev->rmse));
            double a = (double)prev->rays / prev->texels, b = (double)r->rays / r->texels;
            return exp(log(a) + t * log(b / a));
        }
        prev = r;
    }
    return NAN;
}

/* ---------------------------------------------------------------- main */

static int usage(void)
{
    fprintf(stderr, "usage: bench_accuracy [--quick] [--out DIR] [--seed N] [--threads N] [--repeat N]\n");
    return 2;
}

int main(int argc, char **argv)
{
    int quick = 0;
    const char *out_dir = "bench-results";
    bench_settings bs = {64, 0, 1, 1};
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i];
        if (!strcmp(a, "--quick"))
            quick = 1;
        else if (i + 1 < argc && !strcmp(a, "--out"))
            out_dir = argv[++i];
        else if (i + 1 < argc && !strcmp(a, "--seed"))
            bs.seed = strtoull(argv[++i], NULL, 10);
        else if (i + 1 < argc && !strcmp(a, "--threads"))
            bs.threads = atoi(argv[++i]);
        else if (i + 1 < argc && !strcmp(a, "--repeat"))
            bs.repeat = atoi(argv[++i]);
        else
            return usage();
    }
    if (bs.threads < 0 || bs.repeat < 1)
        return usage();
    if (mkdir(out_dir, 0777) != 0 && errno != EEXIST) {
        fprintf(stderr, "bench_accuracy: %s: cannot create: %s\n", out_dir, strerror(errno));
        return 4;
    }
    bs.size = quick ? 48 : 64;

    static const int samples_full[] = {16, 32, 64, 128, 256, 512, 1024, 2048, 4096};
    static const int samples_quick[] = {16, 64, 256, 1024};
    /* Adaptive targets: fine enough steps (about 1.4x) to interpolate the rays adaptive needs
     * for the RMSE of uniform sobol at 64, 256 and 1024. */
    static const double targets_full[] = {0.1,   0.07,  0.05,   0.035, 0.025, 0.018,
                                          0.0125, 0.009, 0.0063, 0.0045, 0.0032, 0.0022},
                        targets_quick[] = {0.1, 0.05, 0.02, 0.01, 0.005};
    static const int ss_samples_full[] = {64, 256}, ss_samples_quick[] = {256};
    const int *samples = quick ? samples_quick : samples_full;
    const int n_samples = quick ? 4 : 9;
    const double *targets = quick ? targets_quick : targets_full;
    const int n_targets = quick ? 5 : 12;
    const int *ss_samples = quick ? ss_samples_quick : ss_samples_full;
    const int n_ss_samples = quick ? 1 : 2;
    const int max_samples = samples[n_samples - 1];
    const int ref_samples = quick ? 4096 : 16384;
    const mb_sampler_kind kinds[3] = {MB_SAMPLER_RANDOM, MB_SAMPLER_STRATIFIED, MB_SAMPLER_SOBOL};

    fixture fixtures[FIXTURES] = {
        {"well", FIX_WELL, {1.0, 1.0, 128}, INFINITY, {0}, {0}, NULL, NULL, {0, 0}},
        {"trench", FIX_TRENCH, {1.0, 1.0, 200.0}, INFINITY, {0}, {0}, NULL, NULL, {0, 0}},
        {"wall", FIX_WALL, {1.0, 0.05, 2.05}, INFINITY, {0}, {0}, NULL, NULL, {0, 0}},
        {"sculpt", FIX_SCULPT, {0, 0, 0}, 0, {0}, {0}, NULL, NULL, {0, 0}},
    };
    run_result *runs[FIXTURES];
    int run_counts[FIXTURES] = {0, 0, 0, 0};
    knob_result knobs[KNOBS];
    int knob_count = 0;
    mb_error err = {{0}};
    int status = 0;
    double t_start = mb_seconds_now();

    for (int k = 0; k < FIXTURES && !status; ++k) {
        fixture *f = &fixtures[k];
        runs[k] = calloc(MAX_RUNS, sizeof *runs[k]);
        if (!runs[k] || fixture_build(f, &err) != MB_OK || fixture_check_uv_map(f, &err) != MB_OK ||
            fixture_truth(f, &bs, ref_samples, &err) != MB_OK) {
            fprintf(stderr, "bench_accuracy: %s: %s\n", f->name, runs[k] ? err.message : "out of memory");
            status = 1;
            break;
        }
        run_result *rr = runs[k];
        int *nr = &run_counts[k];
        bake_output floor_first;
        memset(&floor_first, 0, sizeof floor_first);
        /* Sweep: every sampler at every count, supersample 1. */
        for (int s = 0; s < 3 && !status; ++s)
            for (int i = 0; i < n_samples && !status; ++i) {
                bake_spec spec = {kinds[s], 1, samples[i], 0, 0, 0, 0};
                int keep = f->kind != FIX_SCULPT && kinds[s] == MB_SAMPLER_SOBOL && i == n_samples - 1;
                fprintf(stderr, "bench_accuracy: %s %s %d...\n", f->name, mb_sampler_name(kinds[s]), samples[i]);
                if (run_point(f, "sweep", &spec, &bs, &rr[(*nr)++], keep ? &floor_first : NULL, &err) != MB_OK)
                    status = 1;
            }
        /* Supersampling: K = 2 and 4 at a few counts (the rays are spread, not multiplied). */
        for (int s = 0; s < 3 && !status; ++s)
            for (int i = 0; i < n_ss_samples && !status; ++i)
                for (int K = 2; K <= 4 && !status; K *= 2) {
                    bake_spec spec = {kinds[s], K, ss_samples[i], 0, 0, 0, 0};
                    fprintf(stderr, "bench_accuracy: %s %s %d supersample %d...\n", f->name,
                            mb_sampler_name(kinds[s]), ss_samples[i], K);
                    if (run_point(f, "supersample", &spec, &bs, &rr[(*nr)++], NULL, &err) != MB_OK)
                        status = 1;
                }
        /* Adaptive sobol to each target, up to the sweep's largest count. */
        for (int e = 0; e < n_targets && !status; ++e) {
            bake_spec spec = {MB_SAMPLER_SOBOL, 1, 0, targets[e], max_samples, 0, 0};
            fprintf(stderr, "bench_accuracy: %s adaptive %.3f...\n", f->name, targets[e]);
            if (run_point(f, "adaptive", &spec, &bs, &rr[(*nr)++], NULL, &err) != MB_OK)
                status = 1;
        }
        /* The error floor of the analytic fixtures: a second seed of the largest sobol run. */
        if (!status && floor_first.ao) {
            run_result *fr = &rr[(*nr)++];
            *fr = *find_run(rr, *nr - 1, "sweep", MB_SAMPLER_SOBOL, 1, max_samples);
            fr->role = "floor";
            fprintf(stderr, "bench_accuracy: %s error floor (second seed)...\n", f->name);
            if (cross_seed(f, &fr->spec, &floor_first, &bs, fr, &err) != MB_OK)
                status = 1;
        }
        bake_output_free(&floor_first);
        /* The other knobs, priced on the sculpt. */
        if (!status && f->kind == FIX_SCULPT) {
            const int knob_samples = 256;
            bench_settings kbs = bs;
            kbs.size = 2 * bs.size; /* millions of rays per bake, so timings are not all overhead */
            bake_output base;
            bake_spec spec = {MB_SAMPLER_SOBOL, 1, knob_samples, 0, 0, 0, 0};
            fprintf(stderr, "bench_accuracy: sculpt knobs...\n");
            double lo[3], hi[3];
            const double high_diag = mb_mesh_bounds(&f->high, lo, hi), low_diag = mb_mesh_bounds(&f->low, lo, hi);
            if (bake_fixture(f, &spec, kbs.seed, &kbs, &base, &err) != MB_OK) {
                status = 1;
            } else {
                const double ao_fractions[] = {0.05, 0.1, 0.2, 0.5, INFINITY};
                for (int i = 0; i < 5 && !status; ++i) {
                    char value[48];
                    if (isinf(ao_fractions[i]))
                        snprintf(value, sizeof value, "unlimited");
                    else
                        snprintf(value, sizeof value, "%.0f%% of diagonal%s", 100 * ao_fractions[i],
                                 ao_fractions[i] == 0.1 ? " (default)" : "");
                    if (knob_bake(f, "ao_distance", value, ao_fractions[i] * high_diag, 0, knob_samples, &kbs, &base,
                                  &knobs[knob_count++], &err) != MB_OK)
                        status = 1;
                }
                const double ray_fractions[] = {0.01, 0.05, 0.2};
                for (int i = 0; i < 3 && !status; ++i) {
                    char value[48];
                    snprintf(value, sizeof value, "%.0f%% of low diagonal%s", 100 * ray_fractions[i],
                             ray_fractions[i] == 0.05 ? " (default)" : "");
                    if (knob_bake(f, "ray_front/back", value, 0, ray_fractions[i] * low_diag, knob_samples, &kbs, &base,
                                  &knobs[knob_count++], &err) != MB_OK)
                        status = 1;
                }
                bake_output_free(&base);
                if (!status && bvh_pair(f, quick ? 20000 : 60000, knob_samples, &bs, &knobs[knob_count], &err) != MB_OK)
                    status = 1;
                knob_count += status ? 0 : 2;
            }
        }
        if (status)
            fprintf(stderr, "bench_accuracy: %s: %s\n", f->name, err.message);
    }

    /* CSVs. */
    char path[4096], knob_path[4096];
    snprintf(path, sizeof path, "%s/accuracy.csv", out_dir);
    snprintf(knob_path, sizeof knob_path, "%s/accuracy_knobs.csv", out_dir);
    if (!status && (write_run_csv(path, fixtures, (const run_result *const *)runs, run_counts, &bs, &err) != MB_OK ||
                    write_knob_csv(knob_path, knobs, knob_count, &err) != MB_OK))
        status = 1;
    if (status)
        fprintf(stderr, "bench_accuracy: %s\n", err.message);

    if (!status) {
        const int sculpt = FIXTURES - 1;
        printf("## AO accuracy against time (%dx%d texels, %s run)\n\n", bs.size, bs.size, quick ? "quick" : "full");
        printf("RMSE against the exact AO at texel centres (well, trench, wall) or a converged reference "
               "(sculpt: %d-triangle sculpt fixture, 2 x %d sobol samples; its own RMSE is about %.5f). "
               "Seconds are the bake stage on %d threads.\n\n",
               SCULPT_TRIANGLES, ref_samples, fixtures[sculpt].ref_rmse[0], runs[0][0].threads);
        printf("| fixture | sampler | samples | rays | seconds | Mrays/s | RMSE | p99 | max | bias |\n");
        printf("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
        for (int k = 0; k < FIXTURES; ++k)
            for (int i = 0; i < run_counts[k]; ++i) {
                const run_result *r = &runs[k][i];
                if (strcmp(r->role, "sweep"))
                    continue;
                printf("| %s | %s | %d | %llu | %.3f | %.2f | %.5f | %.5f | %.5f | %+.5f |\n", fixtures[k].name,
                       mb_sampler_name(r->spec.sampler), r->spec.samples, (unsigned long long)r->rays, r->seconds,
                       r->mrays, r->rmse, r->p99, r->max, r->bias);
            }
        printf("\n### Convergence: fitted slope of log RMSE against log samples (%d..%d)\n\n", samples[0], max_samples);
        printf("| fixture | random | stratified | sobol |\n|---|---:|---:|---:|\n");
        for (int k = 0; k < FIXTURES; ++k) {
            printf("| %s |", fixtures[k].name);
            for (int s = 0; s < 3; ++s) {
                double slope;
                if (convergence_slope(runs[k], run_counts[k], kinds[s], &slope))
                    printf(" %.3f |", slope);
                else
                    printf(" - |");
            }
            printf("\n");
        }
        printf("\nIndependent random rays give -0.5; on the sculpt the slope flattens where the error nears "
               "the reference's own.\n");

        printf("\n### Target: sobol at 64 samples at most the RMSE of random at 256\n\n");
        printf("| fixture | sobol 64 | random 256 | random 64 | rays random needs for sobol-64's RMSE | met |\n");
        printf("|---|---:|---:|---:|---:|---|\n");
        for (int k = 0; k < FIXTURES; ++k) {
            const run_result *s64 = find_run(runs[k], run_counts[k], "sweep", MB_SAMPLER_SOBOL, 1, 64);
            const run_result *r256 = find_run(runs[k], run_counts[k], "sweep", MB_SAMPLER_RANDOM, 1, 256);
            const run_result *r64 = find_run(runs[k], run_counts[k], "sweep", MB_SAMPLER_RANDOM, 1, 64);
            if (!s64 || !r256 || !r64)
                continue;
            double need = rays_for_rmse(runs[k], run_counts[k], MB_SAMPLER_RANDOM, s64->rmse);
            printf("| %s | %.5f | %.5f | %.5f | %.0f | %s |\n", fixtures[k].name, s64->rmse, r256->rmse, r64->rmse,
                   need, s64->rmse <= r256->rmse ? "yes" : "**missed**");
        }

        printf("\n### Supersampling: the rays are spread over K x K sub-positions, not multiplied\n\n");
        printf("RMSE against the centre value and against the footprint mean (analytic: 8 x 8 points per "
               "texel; sculpt: a 4 x 4-supersampled reference, own RMSE about %.5f).\n\n",
               fixtures[sculpt].ref_rmse[1]);
        printf("| fixture | sampler | samples | K | seconds | RMSE centre | RMSE footprint |\n");
        printf("|---|---|---:|---:|---:|---:|---:|\n");
        for (int k = 0; k < FIXTURES; ++k)
            for (int s = 0; s < 3; ++s)
                for (int i = 0; i < n_ss_samples; ++i)
                    for (int K = 1; K <= 4; K *= 2) {
                        const run_result *r = find_run(runs[k], run_counts[k], K == 1 ? "sweep" : "supersample",
                                                       kinds[s], K, ss_samples[i]);
                        if (r)
                            printf("| %s | %s | %d | %d | %.3f | %.5f | %.5f |\n", fixtures[k].name,
                                   mb_sampler_name(kinds[s]), ss_samples[i], K, r->seconds, r->rmse, r->rmse_footprint);
                    }

        printf("\n### Adaptive sampling (sobol, --ao-error E, samples 16..%d)\n\n", max_samples);
        printf("Within h: texels whose error is at most their own reported half-width; within E: at most the "
               "target. Uniform rays for this RMSE: the sobol sweep's rays per texel at the same RMSE "
               "(log-log interpolation).\n\n");
        printf("| fixture | E | rays/texel | rays p50 | rays p99 | rays max | at min | seconds | RMSE | p99 | max | "
               "within h | within E | uniform sobol rays for this RMSE | ratio |\n");
        printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
        for (int k = 0; k < FIXTURES; ++k)
            for (int i = 0; i < run_counts[k]; ++i) {
                const run_result *r = &runs[k][i];
                if (strcmp(r->role, "adaptive"))
                    continue;
                double per = (double)r->rays / (double)r->texels;
                double uniform = rays_for_rmse(runs[k], run_counts[k], MB_SAMPLER_SOBOL, r->rmse);
                printf("| %s | %.4f | %.0f | %.0f | %.0f | %.0f | %.1f%% | %.3f | %.5f | %.5f | %.5f | %.3f | %.3f | %.0f | "
                       "%.2f |\n",
                       fixtures[k].name, r->spec.ao_error, per, r->rays_p50, r->rays_p99, r->rays_max,
                       100 * r->share_min, r->seconds, r->rmse, r->p99, r->max, r->within_half, r->within_target,
                       uniform, uniform / per);
            }

        printf("\n### Target: adaptive reaches uniform sobol's RMSE with at least 2x fewer rays\n\n");
        printf("Adaptive rays per texel for the RMSE of uniform sobol at N samples (log-log interpolation between "
               "the targets above); the ratio is N over them.\n\n");
        printf("| fixture | N | uniform RMSE | adaptive rays | ratio | met |\n|---|---:|---:|---:|---:|---|\n");
        static const int goal_samples[] = {64, 256, 1024};
        for (int k = 0; k < FIXTURES; ++k)
            for (int g = 0; g < 3; ++g) {
                const run_result *u = find_run(runs[k], run_counts[k], "sweep", MB_SAMPLER_SOBOL, 1, goal_samples[g]);
                if (!u)
                    continue;
                double need = adaptive_rays_for_rmse(runs[k], run_counts[k], u->rmse);
                printf("| %s | %d | %.5f | %.0f | %.2f | %s |\n", fixtures[k].name, goal_samples[g], u->rmse, need,
                       goal_samples[g] / need, isnan(need) ? "not bracketed" : goal_samples[g] >= 2 * need ? "yes" : "**missed**");
            }

        printf("\n### The other knobs (sculpt, sobol, 256 samples, %dx%d)\n\n", 2 * bs.size, 2 * bs.size);
        printf("| knob | value | scene build s | bake/trace s | Mrays/s | misses | mean AO | mean abs diff |\n");
        printf("|---|---|---:|---:|---:|---:|---:|---:|\n");
        for (int i = 0; i < knob_count; ++i) {
            const knob_result *k = &knobs[i];
            printf("| %s | %s | %.3f | %.3f | %.2f | %llu | %.4f | %.5f |\n", k->knob, k->value, k->build_seconds,
                   k->seconds, k->mrays, (unsigned long long)k->miss_texels, k->mean_ao, k->mean_abs_diff);
        }
        printf("\nao_distance and ray_front/back: whole bakes (Mrays/s counts projection and AO rays); mean abs "
               "diff against the default bake. bvh: the same AO rays from high-poly surface points through "
               "mb_ao_trace; mean abs diff is the per-point open-fraction difference from the robust scene.\n");

        printf("\n### Error floor (sobol, %d samples, two seeds)\n\n", max_samples);
        for (int k = 0; k < FIXTURES; ++k)
            for (int i = 0; i < run_counts[k]; ++i) {
                const run_result *r = &runs[k][i];
                if (strcmp(r->role, "floor"))
                    continue;
                double s = r->sys_ms, se = r->sys_se;
                char sys[96];
                if (s > 2 * se)
                    snprintf(sys, sizeof sys, "systematic %.5f (+-%.5f)", sqrt(s), se / (2 * sqrt(s)));
                else
                    snprintf(sys, sizeof sys, "systematic not resolved (< %.5f)", sqrt(fmax(0, s) + 2 * se));
                printf("- %s: RMSE %.5f, %s; bias %+.5f\n", fixtures[k].name, r->rmse, sys, r->bias);
            }
        printf("\n8-bit storage adds RMSE 1/255/sqrt(12) = %.5f.\n", 1.0 / 255.0 / sqrt(12.0));
        char machine[512];
        machine_line(machine, sizeof machine);
        printf("\nMachine: %s; bake threads %d; maskbake %s; seed %llu; %s run, %.1f s in total; load average "
               "shared.\n",
               machine, runs[0][0].threads, MB_VERSION_STRING, (unsigned long long)bs.seed, quick ? "quick" : "full",
               mb_seconds_now() - t_start);
        fprintf(stderr, "bench_accuracy: wrote %s and %s\n", path, knob_path);
    }
    for (int k = 0; k < FIXTURES; ++k) {
        free(runs[k]);
        free(fixtures[k].centre);
        free(fixtures[k].footprint);
        mb_mesh_free(&fixtures[k].low);
        mb_mesh_free(&fixtures[k].high);
    }
    return status;
}
