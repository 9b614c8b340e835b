/* bench_accuracy.c - what accuracy costs in time: AO error against exact references versus
 * bake seconds and rays, so a user picks a sample count and supersampling knowingly.
 *
 * Bakes AO with mb_bake (infinite AO distance, no padding, a fixed seed, all cores) on the
 * fixtures with closed-form answers: the well (r = 1, h = 1, 128 segments), the trench
 * (w = 1, h = 1, L = 200) and the wall (H = 1, floor from a = 0.05 to 2.05). Each run is
 * compared, over covered texels whose projection hit, with the analytic AO at the texel
 * centre's floor position (the UV -> position maps documented in fixtures.h, checked here
 * against the low poly's vertices): RMSE, p99 and max absolute error, mean signed error (bias),
 * bake seconds (stats.seconds_bake, which includes rasterization and projection), AO rays and
 * Mrays/s. Also prints, per fixture and size, the least-squares slope of log RMSE against
 * log samples (independent random rays give -0.5), the RMSE pure ray noise would give
 * (sqrt(mean V(1-V) / rays per texel), the estimator being binomial), a model-free estimate of
 * the systematic (raster, projection, geometry) error from two seeds of a separate 64x64 bake
 * with many rays (E[e1 e2] = mean s^2 because the two runs' noise is independent), and the
 * RMSE an 8-bit store adds.
 *
 * usage: bench_accuracy [--quick] [--csv FILE] [--seed N] [--threads N] [--repeat N]
 *   --quick     size 64, samples 16/64/256, supersample 2 at 64; floor at 1024 samples (~5 s)
 *   default     sizes 64 and 128, samples 16..1024 (powers of 2), supersample 2 at 64 and 256;
 *               floor at 16384 samples (about 80 s on 2 cores, two thirds of it the floor)
 *   --csv FILE  where the CSV goes (default bench-accuracy.csv in the working directory)
 *   --repeat N  bake each point N times and keep the fastest (the result bits are identical)
 * stdout is a Markdown table (README-embeddable) followed by the summary lines; progress goes
 * to stderr. Not a test: it prints figures and asserts nothing about them. */
#define _GNU_SOURCE /* sched_getaffinity, for the same CPU count `nproc` prints */
#include "fixtures.h"
#include "maskbake.h"

#include <math.h>
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---------------------------------------------------------------- fixtures and references */

typedef enum fixture_kind { FIX_WELL, FIX_TRENCH, FIX_WALL } fixture_kind;

typedef struct fixture {
    const char *name;
    fixture_kind kind;
    double p[3];        /* well: r, h, -; trench: w, h, L; wall: H, a0, a1 */
    mb_mesh low, high;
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
    }
}

/* Exact AO (cosine-weighted open fraction, infinite distance) at the floor point under (u, v). */
static double fixture_reference(const fixture *f, double u, double v)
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
    }
    return mb_error_set(err, MB_ERR_USAGE, "unknown fixture");
}

/* The reference is only as good as the UV -> position map: check it on every low-poly corner,
 * so a change in a fixture's layout stops the benchmark instead of skewing its figures. */
static mb_result fixture_check_uv_map(const fixture *f, mb_error *err)
{
    const mb_mesh *m = &f->low;
    for (size_t c = 0; c < 3 * m->triangle_count; ++c) {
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

/* ---------------------------------------------------------------- one run */

typedef struct run_config {
    int size, supersample, samples;
} run_config;

typedef struct run_result {
    run_config cfg;
    uint64_t texels;      /* texels compared: covered and found on the high poly */
    uint64_t rays;
    int threads;          /* as the bake resolved them */
    double seconds, mrays;
    double rmse, p99, max, bias;
    double noise_rmse;    /* RMSE pure binomial ray noise would give */
    double bias_se;       /* standard error of bias from ray noise alone */
    double sys_ms, sys_se; /* floor runs: two-seed mean square of the systematic error, its
                            * standard error; NAN in the sweep */
} run_result;

typedef struct bench_settings {
    uint64_t seed;
    int threads, repeat;
} bench_settings;

static int compare_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Bakes one configuration (the fastest of `repeat` bakes counts) and keeps the AO plane in
 * *ao (caller frees) for the cross-seed estimate. */
static mb_result bake_once(const fixture *f, const run_config *cfg, uint64_t seed, const bench_settings *bs,
                           float **ao, uint8_t **valid, mb_bake_stats *stats, mb_error *err)
{
    mb_bake_options o;
    memset(&o, 0, sizeof o);
    o.width = o.height = cfg->size;
    o.samples = cfg->samples;
    o.supersample = cfg->supersample;
    o.ao_distance = INFINITY;
    o.padding = MB_PADDING_NONE;
    o.seed = seed;
    o.threads = bs->threads;
    double best = INFINITY;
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
        *stats = res.stats;
        stats->seconds_bake = best;
        size_t n = (size_t)cfg->size * (size_t)cfg->size;
        *ao = malloc(n * sizeof **ao);
        *valid = malloc(n);
        if (!*ao || !*valid || !res.signals[MB_SIG_AO]) {
            free(*ao);
            free(*valid);
            *ao = NULL;
            *valid = NULL;
            mb_bake_result_free(&res);
            return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory (or no AO plane)", f->name);
        }
        memcpy(*ao, res.signals[MB_SIG_AO], n * sizeof **ao);
        for (size_t i = 0; i < n; ++i)
            (*valid)[i] = res.coverage[i] && !res.miss[i];
        mb_bake_result_free(&res);
    }
    return MB_OK;
}

/* Exact AO at every texel centre, row-major (row j is v in [j/S, (j+1)/S)). */
static double *reference_plane(const fixture *f, int size)
{
    double *ref = malloc((size_t)size * (size_t)size * sizeof *ref);
    if (!ref)
        return NULL;
    for (int j = 0; j < size; ++j)
        for (int i = 0; i < size; ++i)
            ref[(size_t)j * size + i] = fixture_reference(f, (i + 0.5) / size, (j + 0.5) / size);
    return ref;
}

static mb_result run_point(const fixture *f, const run_config *cfg, const double *ref, const bench_settings *bs,
                           run_result *out, float **keep_ao, uint8_t **keep_valid, mb_error *err)
{
    float *ao = NULL;
    uint8_t *valid = NULL;
    mb_bake_stats st;
    mb_result r = bake_once(f, cfg, bs->seed, bs, &ao, &valid, &st, err);
    if (r != MB_OK)
        return r;
    size_t n = (size_t)cfg->size * (size_t)cfg->size, m = 0;
    double *abs_err = malloc(n * sizeof *abs_err);
    if (!abs_err) {
        free(ao);
        free(valid);
        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory", f->name);
    }
    double sum = 0, sum2 = 0, var = 0, mx = 0;
    for (size_t i = 0; i < n; ++i) {
        if (!valid[i])
            continue;
        double e = (double)ao[i] - ref[i];
        sum += e;
        sum2 += e * e;
        var += ref[i] * (1.0 - ref[i]);
        mx = fmax(mx, fabs(e));
        abs_err[m++] = fabs(e);
    }
    memset(out, 0, sizeof *out);
    out->sys_ms = out->sys_se = NAN;
    out->cfg = *cfg;
    out->texels = m;
    out->rays = st.rays_ao;
    out->threads = st.threads;
    out->seconds = st.seconds_bake;
    out->mrays = st.seconds_bake > 0 ? (double)st.rays_ao / st.seconds_bake * 1e-6 : 0;
    if (m) {
        qsort(abs_err, m, sizeof *abs_err, compare_double);
        size_t k = (size_t)ceil(0.99 * (double)m);
        out->p99 = abs_err[k ? k - 1 : 0];
        out->rmse = sqrt(sum2 / m);
        out->max = mx;
        out->bias = sum / m;
        double rays_per_texel = (double)st.rays_ao / (double)m;
        out->noise_rmse = sqrt(var / m / rays_per_texel);
        out->bias_se = out->noise_rmse / sqrt((double)m);
    }
    free(abs_err);
    if (keep_ao) {
        *keep_ao = ao;
        *keep_valid = valid;
    } else {
        free(ao);
        free(valid);
    }
    return MB_OK;
}

/* Systematic RMSE from two independent seeds: e1 = s + n1, e2 = s + n2 with independent
 * zero-mean noise, so mean(e1 e2) estimates mean(s^2) without any noise model. */
static mb_result cross_seed(const fixture *f, const run_config *cfg, const double *ref, const float *ao1,
                            const uint8_t *valid1, const bench_settings *bs, double *sys_ms, double *sys_se,
                            mb_error *err)
{
    bench_settings once = *bs;
    once.repeat = 1;
    float *ao2 = NULL;
    uint8_t *valid2 = NULL;
    mb_bake_stats st;
    mb_result r = bake_once(f, cfg, bs->seed ^ 0x9e3779b97f4a7c15ull, &once, &ao2, &valid2, &st, err);
    if (r != MB_OK)
        return r;
    size_t n = (size_t)cfg->size * (size_t)cfg->size, m = 0;
    double s = 0, s2 = 0;
    for (size_t i = 0; i < n; ++i)
        if (valid1[i] && valid2[i]) {
            double p = ((double)ao1[i] - ref[i]) * ((double)ao2[i] - ref[i]);
            s += p;
            s2 += p * p;
            ++m;
        }
    *sys_ms = m ? s / m : 0;
    *sys_se = m > 1 ? sqrt(fmax(0, s2 / m - *sys_ms * *sys_ms) / (double)(m - 1)) : 0;
    free(ao2);
    free(valid2);
    return MB_OK;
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

static void csv_row(FILE *f, const char *fixture, const char *role, const run_result *r, uint64_t seed)
{
    fprintf(f, "%s,%s,%d,%d,%d,%llu,%d,%llu,%llu,%.6f,%.3f,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,", fixture, role,
            r->cfg.size, r->cfg.supersample, r->cfg.samples, (unsigned long long)seed, r->threads,
            (unsigned long long)r->texels, (unsigned long long)r->rays, r->seconds, r->mrays, r->rmse, r->p99,
            r->max, r->bias, r->noise_rmse, r->bias_se);
    if (isnan(r->sys_ms))
        fprintf(f, ",\n"); /* sweep rows have no systematic estimate */
    else
        fprintf(f, "%.6g,%.6g\n", r->sys_ms, r->sys_se);
}

/* One row per run: role "sweep" for the table's runs, "floor" for the two-seed error-floor run. */
static mb_result write_csv(const char *path, const fixture *fixtures, const run_result *const *runs,
                           const int *run_counts, const run_result *floor_runs, int fixture_count,
                           uint64_t seed, mb_error *err)
{
    char tmp[4096];
    if (!mb_temp_path(path, tmp, sizeof tmp))
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: path too long", path);
    FILE *f = fopen(tmp, "w");
    if (!f)
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: cannot create", path);
    fprintf(f, "fixture,role,size,supersample,samples,seed,threads,texels,rays,seconds,mrays_per_s,rmse,p99,max,"
               "bias,noise_rmse,bias_se,systematic_ms,systematic_ms_se\n");
    for (int k = 0; k < fixture_count; ++k) {
        for (int i = 0; i < run_counts[k]; ++i)
            csv_row(f, fixtures[k].name, "sweep", &runs[k][i], seed);
        csv_row(f, fixtures[k].name, "floor", &floor_runs[k], seed);
    }
    int bad = ferror(f);
    if (fclose(f) != 0 || bad) {
        remove(tmp);
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: write failed", path);
    }
    return mb_commit_file(tmp, path, err);
}

/* Least-squares slope of log rmse against log samples over the supersample-1 runs of a size. */
static int convergence_slope(const run_result *runs, int count, int size, double *slope, int *lo, int *hi)
{
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int n = 0;
    *lo = 1 << 30;
    *hi = 0;
    for (int i = 0; i < count; ++i) {
        const run_result *r = &runs[i];
        if (r->cfg.size != size || r->cfg.supersample != 1 || !(r->rmse > 0))
            continue;
        double x = log((double)r->cfg.samples), y = log(r->rmse);
        sx += x, sy += y, sxx += x * x, sxy += x * y;
        ++n;
        *lo = r->cfg.samples < *lo ? r->cfg.samples : *lo;
        *hi = r->cfg.samples > *hi ? r->cfg.samples : *hi;
    }
    if (n < 2 || n * sxx - sx * sx <= 0)
        return 0;
    *slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    return n;
}

/* ---------------------------------------------------------------- main */

static int usage(void)
{
    fprintf(stderr, "usage: bench_accuracy [--quick] [--csv FILE] [--seed N] [--threads N] [--repeat N]\n");
    return 2;
}

int main(int argc, char **argv)
{
    int quick = 0;
    const char *csv = "bench-accuracy.csv";
    bench_settings bs = {1, 0, 1};
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i];
        if (!strcmp(a, "--quick"))
            quick = 1;
        else if (i + 1 < argc && !strcmp(a, "--csv"))
            csv = argv[++i];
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

    static const int sizes_full[] = {64, 128}, sizes_quick[] = {64};
    static const int samples_full[] = {16, 32, 64, 128, 256, 512, 1024}, samples_quick[] = {16, 64, 256};
    static const int ss_full[] = {64, 256}, ss_quick[] = {64}; /* sample counts also run at supersample 2 */
    const int *sizes = quick ? sizes_quick : sizes_full, *samples = quick ? samples_quick : samples_full;
    const int *ss_samples = quick ? ss_quick : ss_full;
    const int n_sizes = quick ? 1 : 2, n_samples = quick ? 3 : 7, n_ss = quick ? 1 : 2;
    /* The error floor: the systematic part is small, so it is measured apart from the table,
     * with enough rays that the two-seed estimate resolves it below an 8-bit step. */
    const run_config floor_cfg = {64, 1, quick ? 1024 : 16384};

    enum { FIXTURES = 3 };
    fixture fixtures[FIXTURES] = {
        {"well", FIX_WELL, {1.0, 1.0, 128}, {0}, {0}},
        {"trench", FIX_TRENCH, {1.0, 1.0, 200.0}, {0}, {0}},
        {"wall", FIX_WALL, {1.0, 0.05, 2.05}, {0}, {0}},
    };
    const int per_fixture = n_sizes * (n_samples + n_ss);
    run_result *runs[FIXTURES] = {NULL, NULL, NULL};
    int run_counts[FIXTURES] = {0, 0, 0};
    /* Per fixture: the error-floor run (with its two-seed systematic estimate) and the mean
     * V(1-V) over the first size's texels. */
    run_result floor_runs[FIXTURES];
    double mean_var[FIXTURES] = {0};
    memset(floor_runs, 0, sizeof floor_runs);
    mb_error err = {{0}};
    int status = 0, threads_used = 0;
    double t_start = mb_seconds_now();

    for (int k = 0; k < FIXTURES && !status; ++k) {
        fixture *f = &fixtures[k];
        runs[k] = calloc((size_t)per_fixture, sizeof *runs[k]);
        if (!runs[k] || fixture_build(f, &err) != MB_OK || fixture_check_uv_map(f, &err) != MB_OK) {
            fprintf(stderr, "bench_accuracy: %s\n", runs[k] ? err.message : "out of memory");
            status = 1;
            break;
        }
        for (int si = 0; si < n_sizes && !status; ++si) {
            const int size = sizes[si];
            double *ref = reference_plane(f, size);
            if (!ref) {
                fprintf(stderr, "bench_accuracy: out of memory\n");
                status = 1;
                break;
            }
            if (si == 0)
                for (size_t i = 0; i < (size_t)size * size; ++i)
                    mean_var[k] += ref[i] * (1.0 - ref[i]) / ((double)size * size);
            for (int pi = 0; pi < n_samples + n_ss && !status; ++pi) {
                const int sweep = pi < n_samples;
                run_config cfg = {size, sweep ? 1 : 2, sweep ? samples[pi] : ss_samples[pi - n_samples]};
                fprintf(stderr, "bench_accuracy: %s %dx%d supersample %d, %d samples...\n", f->name, size, size,
                        cfg.supersample, cfg.samples);
                run_result *rr = &runs[k][run_counts[k]];
                if (run_point(f, &cfg, ref, &bs, rr, NULL, NULL, &err) != MB_OK) {
                    fprintf(stderr, "bench_accuracy: %s: %s\n", f->name, err.message);
                    status = 1;
                } else {
                    ++run_counts[k];
                    if (rr->texels != (uint64_t)size * size)
                        fprintf(stderr, "bench_accuracy: %s %d: only %llu of %d texels covered and hit\n", f->name,
                                size, (unsigned long long)rr->texels, size * size);
                }
            }
            free(ref);
        }
        if (status)
            break;
        fprintf(stderr, "bench_accuracy: %s error floor, %dx%d, 2 seeds x %d samples...\n", f->name,
                floor_cfg.size, floor_cfg.size, floor_cfg.samples);
        bench_settings once = bs;
        once.repeat = 1;
        double *ref = reference_plane(f, floor_cfg.size);
        float *ao = NULL;
        uint8_t *valid = NULL;
        if (!ref || run_point(f, &floor_cfg, ref, &once, &floor_runs[k], &ao, &valid, &err) != MB_OK ||
            cross_seed(f, &floor_cfg, ref, ao, valid, &once, &floor_runs[k].sys_ms, &floor_runs[k].sys_se,
                       &err) != MB_OK) {
            fprintf(stderr, "bench_accuracy: %s: %s\n", f->name, ref ? err.message : "out of memory");
            status = 1;
        }
        free(ref);
        free(ao);
        free(valid);
    }
    if (!status && run_counts[0])
        threads_used = runs[0][0].threads; /* what threads 0 resolved to */
    if (!status && write_csv(csv, fixtures, (const run_result *const *)runs, run_counts, floor_runs, FIXTURES,
                             bs.seed, &err) != MB_OK) {
        fprintf(stderr, "bench_accuracy: %s\n", err.message);
        status = 1;
    }

    if (!status) {
        printf("| fixture | size | supersample | samples | rays | seconds | Mrays/s | RMSE | p99 | max | bias |\n");
        printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
        for (int k = 0; k < FIXTURES; ++k)
            for (int i = 0; i < run_counts[k]; ++i) {
                const run_result *r = &runs[k][i];
                printf("| %s | %d | %d | %d | %llu | %.3f | %.1f | %.5f | %.5f | %.5f | %+.5f |\n", fixtures[k].name,
                       r->cfg.size, r->cfg.supersample, r->cfg.samples, (unsigned long long)r->rays, r->seconds,
                       r->mrays, r->rmse, r->p99, r->max, r->bias);
            }
        printf("\nConvergence: least-squares slope of log RMSE against log samples (supersample 1; "
               "independent random rays give -0.5):\n\n");
        for (int k = 0; k < FIXTURES; ++k)
            for (int si = 0; si < n_sizes; ++si) {
                double slope;
                int lo, hi, n = convergence_slope(runs[k], run_counts[k], sizes[si], &slope, &lo, &hi);
                if (n)
                    printf("- %s %dx%d: slope %.3f over %d points (%d..%d samples)\n", fixtures[k].name, sizes[si],
                           sizes[si], slope, n, lo, hi);
            }
        printf("\nNoise versus systematic error (%dx%d, supersample 1, %d samples): pure ray noise would give "
               "RMSE sqrt(mean V(1-V)/N); the systematic (raster, projection, geometry) part is estimated from "
               "two seeds as sqrt(mean e1*e2):\n\n",
               floor_cfg.size, floor_cfg.size, floor_cfg.samples);
        for (int k = 0; k < FIXTURES; ++k) {
            const run_result *r = &floor_runs[k];
            /* The estimate of mean(s^2) has its own noise: quote a bound when it is within two
             * standard errors of zero. */
            double s = r->sys_ms, se = r->sys_se;
            char sys[96];
            if (s > 2 * se)
                snprintf(sys, sizeof sys, "systematic %.5f (+-%.5f)", sqrt(s), se / (2 * sqrt(s)));
            else
                snprintf(sys, sizeof sys, "systematic not resolved (< %.5f)", sqrt(fmax(0, s) + 2 * se));
            printf("- %s: RMSE %.5f, noise-only %.5f, %s; bias %+.5f (+-%.5f from noise alone); max %.5f\n",
                   fixtures[k].name, r->rmse, r->noise_rmse, sys, r->bias, r->bias_se, r->max);
        }
        const double q = 1.0 / 255.0 / sqrt(12.0);
        printf("\n8-bit quantisation: storing AO in 8 bits adds RMSE 1/255/sqrt(12) = %.5f (uniform rounding "
               "error); ray noise falls to that level at about", q);
        for (int k = 0; k < FIXTURES; ++k)
            printf("%s %.0f rays (%s)", k ? "," : "", mean_var[k] / (q * q), fixtures[k].name);
        printf(" per texel.\n");
        char machine[512];
        machine_line(machine, sizeof machine);
        printf("\nMachine: %s; bake threads %d; maskbake %s; seed %llu; %s run, %.1f s in total.\n", machine,
               threads_used, MB_VERSION_STRING, (unsigned long long)bs.seed, quick ? "quick" : "full",
               mb_seconds_now() - t_start);
        fprintf(stderr, "bench_accuracy: wrote %s\n", csv);
    }
    for (int k = 0; k < FIXTURES; ++k) {
        free(runs[k]);
        mb_mesh_free(&fixtures[k].low);
        mb_mesh_free(&fixtures[k].high);
    }
    return status;
}
