/* bake.c - mb_bake: resolve the options, plan the passes the requested signals need (plan.c),
 * build the scene only when a planned pass reads the high poly, run the planned passes over
 * every tile in parallel (deterministically), then pad every baked plane.
 *
 * The tile loop, per tile: rasterize the K x K sample positions, and the footprint's positions
 * when a planned pass reads the footprint (footprint.h); then row by row, project every covered
 * position once (the projection's and the footprint's, each when planned; then the further
 * positions of the row's texels the footprint refines, rasterized and projected texel by texel)
 * and run each planned pass's hooks (pass.h) over the row's texels, with the hits of the input
 * it reads. Rows keep the projection's hits small (one row of K x K hits) and let each pass be
 * timed per row rather than per texel. A texel's value depends only on its
 * own samples, never on the tile size or the thread.
 *
 * Validity (what padding grows from): for the passes that read the projection, a texel is valid
 * when it is covered and some sample position's projection hit; for the others (the footprint's
 * readers too), when the pass's end hook reported a value from samples. Invalid texels hold the signal's neutral value until
 * padding fills those within reach of valid ones.
 */
#include "maskbake.h"

#include "bake/denoise.h"
#include "bake/dilate.h"
#include "bake/pass.h"
#include "bake/plan.h"
#include "bake/scene.h"
#include "bake/throttle.h"

#include <math.h>
#include <omp.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#if defined(__SSE2__) || defined(__x86_64__)
#include <pmmintrin.h>
#include <xmmintrin.h>
#define MB_HAVE_MXCSR 1
#endif

/* A planned pass other than the projection, with what its prepare made. */
typedef struct planned_pass {
    const mb_pass *pass;
    uint32_t inputs;
    void *data;
    uint8_t *valid;   /* its own validity (passes that do not read the projection), or NULL */
    size_t scratch;   /* bytes of per-tile scratch */
} planned_pass;

/* Everything a tile worker reads; shared, read-only during the parallel loop. */
typedef struct bake_job {
    const mb_bake_setup *setup;
    int project;                          /* the projection runs */
    int footprint;                        /* the footprint runs (setup->footprint's positions) */
    int pass_count;
    planned_pass passes[MB_MAX_PASSES];
    int width, supersample;
    int shard_index, shard_count;         /* the tiles baked (1, 0 unsharded: every tile) */
    int tiles_baked;                      /* how many: the progress's whole */
    uint8_t *coverage, *miss;
    mb_denoise_guides *guides;            /* gathered for the denoiser, or NULL */
    mb_normal_map *normal_map;            /* the high poly's, applied for passes with shading_normal, or NULL */
} bake_job;

typedef struct pass_tally {
    uint64_t rays, texels;
    double seconds;
} pass_tally;

/* Counts of one thread (or of the whole bake once summed). */
typedef struct bake_counts {
    uint64_t covered, miss, overlap;
    mb_projection_tally projected; /* every projection's, the footprint's and the passes' own included */
    pass_tally projection, footprint;
    pass_tally passes[MB_MAX_PASSES];
} bake_counts;

/* A worker's buffers, allocated once per thread. */
typedef struct worker {
    mb_texel_sample *samples; /* tile_w * tile_h * K^2 */
    mb_surface_hit *hits;     /* tile_w * K^2: one row */
    uint8_t *hit;             /* tile_w * K^2: 1 where hits[] holds a hit */
    /* The footprint's, with n positions a texel (NULL when it does not run): */
    double (*fp_offsets)[2];  /* tile_w * tile_h * n */
    mb_texel_sample *fp_samples; /* tile_w * tile_h * n */
    mb_surface_hit *fp_hits;  /* tile_w * n: one row */
    uint8_t *fp_hit;          /* tile_w * n */
    /* The refined texels' further positions, e = refined - n of them (NULL when e = 0): */
    double (*rf_offsets)[2];  /* e: scratch */
    mb_texel_sample *rf_samples; /* tile_w * e: one row */
    mb_surface_hit *rf_hits;  /* tile_w * e */
    uint8_t *rf_hit;          /* tile_w * e */
    uint32_t *rf_total;       /* tile_w: the positions the row's texel takes in all, 0 unrefined */
    mb_pass_run runs[MB_MAX_PASSES];
} worker;

static void worker_free(worker *w, int pass_count)
{
    free(w->samples);
    free(w->hits);
    free(w->hit);
    free(w->fp_offsets);
    free(w->fp_samples);
    free(w->fp_hits);
    free(w->fp_hit);
    free(w->rf_offsets);
    free(w->rf_samples);
    free(w->rf_hits);
    free(w->rf_hit);
    free(w->rf_total);
    for (int p = 0; p < pass_count; ++p) {
        free(w->runs[p].state);
        free(w->runs[p].scratch);
    }
}

static int worker_alloc(worker *w, const bake_job *job, size_t tile_w, size_t tile_h)
{
    const size_t kk = (size_t)job->supersample * (size_t)job->supersample;
    memset(w, 0, sizeof *w);
    w->samples = malloc(tile_w * tile_h * kk * sizeof *w->samples);
    w->hits = malloc(tile_w * kk * sizeof *w->hits);
    w->hit = malloc(tile_w * kk);
    int ok = w->samples && w->hits && w->hit;
    if (job->footprint) {
        const size_t n = job->setup->footprint->count;
        w->fp_offsets = malloc(tile_w * tile_h * n * sizeof *w->fp_offsets);
        w->fp_samples = malloc(tile_w * tile_h * n * sizeof *w->fp_samples);
        w->fp_hits = malloc(tile_w * n * sizeof *w->fp_hits);
        w->fp_hit = malloc(tile_w * n);
        ok &= w->fp_offsets && w->fp_samples && w->fp_hits && w->fp_hit;
        const size_t e = job->setup->footprint->refined - n;
        if (e) {
            w->rf_offsets = malloc(e * sizeof *w->rf_offsets);
            w->rf_samples = malloc(tile_w * e * sizeof *w->rf_samples);
            w->rf_hits = malloc(tile_w * e * sizeof *w->rf_hits);
            w->rf_hit = malloc(tile_w * e);
            w->rf_total = malloc(tile_w * sizeof *w->rf_total);
            ok &= w->rf_offsets && w->rf_samples && w->rf_hits && w->rf_hit && w->rf_total;
        }
    }
    for (int p = 0; p < job->pass_count; ++p) {
        const planned_pass *pp = &job->passes[p];
        mb_pass_run *run = &w->runs[p];
        run->setup = job->setup;
        run->data = pp->data;
        run->state = malloc(pp->pass->state_size ? pp->pass->state_size : 1);
        run->scratch = pp->scratch ? malloc(pp->scratch) : NULL;
        ok &= run->state != NULL && (!pp->scratch || run->scratch != NULL);
    }
    return ok;
}

static void projection_tally_add(mb_projection_tally *sum, const mb_projection_tally *t)
{
    sum->samples += t->samples, sum->met += t->met, sum->backfacing += t->backfacing;
    sum->outside_in_differs += t->outside_in_differs;
}

/* Hands a texel's positions to the pass: its first n (positions, hit_of and found from
 * texel->tx * n on; found is read only with reads_hits), then its `extra` further ones, those of
 * a refined texel (the worker's, from texel->tx * stride on). */
static void accumulate_texel(const bake_job *job, const mb_pass *pass, mb_pass_run *run, const mb_pass_texel *texel,
                             const mb_texel_sample *positions, const mb_surface_hit *hit_of, const uint8_t *found,
                             uint32_t n, const worker *wk, uint32_t extra, uint32_t stride, int reads_hits)
{
    const size_t tx = (size_t)texel->tx;
    /* Each position's share of the texel, whose footprint the normal map is filtered over. */
    const double position_side = 1.0 / sqrt((double)(n + extra));
    for (uint32_t j = 0; j < n + extra; ++j) {
        const size_t i = j < n ? tx * n + j : tx * stride + (j - n);
        const mb_texel_sample *at = j < n ? &positions[i] : &wk->rf_samples[i];
        const mb_surface_hit *hit = j < n ? &hit_of[i] : &wk->rf_hits[i];
        if (at->triangle == MB_NO_TRIANGLE || (reads_hits && !(j < n ? found[i] : wk->rf_hit[i])))
            continue;
        double normal[4];
        mb_pass_sample s = {j, at, reads_hits ? hit : NULL, NULL};
        if (pass->shading_normal && reads_hits) {
            mb_normal_map_apply(job->normal_map, job->setup, position_side, at, hit, normal);
            s.normal = normal;
        }
        pass->accumulate(run, texel, &s);
    }
}

static void bake_tile(const bake_job *job, int tile, worker *wk, bake_counts *c)
{
    const mb_bake_setup *setup = job->setup;
    mb_raster_tile_stats rs;
    mb_pass_tile t;
    t.index = tile;
    mb_raster_tile(setup->low, setup->bins, tile, job->supersample, wk->samples, &rs);
    mb_raster_tile_rect(setup->bins, tile, &t.x0, &t.y0, &t.w, &t.h);
    c->overlap += rs.overlap_texels;
    const uint32_t kk = (uint32_t)(job->supersample * job->supersample);
    const uint32_t fn = job->footprint ? setup->footprint->count : 0;
    const uint32_t fe = job->footprint ? setup->footprint->refined - fn : 0; /* a refined texel's further positions */
    if (job->footprint) {
        double t0 = mb_seconds_now();
        mb_raster_tile_stats fs;
        mb_footprint_tile(setup->footprint, setup->low, setup->bins, tile, wk->fp_offsets, wk->fp_samples, &fs);
        c->footprint.seconds += mb_seconds_now() - t0;
    }
    for (int p = 0; p < job->pass_count; ++p)
        if (job->passes[p].pass->tile_begin) {
            double t0 = mb_seconds_now();
            job->passes[p].pass->tile_begin(&wk->runs[p], &t);
            c->passes[p].seconds += mb_seconds_now() - t0;
        }
    for (int ty = 0; ty < t.h; ++ty) {
        const mb_texel_sample *row = wk->samples + (size_t)ty * (size_t)t.w * kk;
        const mb_texel_sample *fp_row = job->footprint ? wk->fp_samples + (size_t)ty * (size_t)t.w * fn : NULL;
        const size_t row_texel = (size_t)(t.y0 + ty) * (size_t)job->width + (size_t)t.x0;
        memset(wk->hit, 0, (size_t)t.w * kk);
        if (job->project) {
            double t0 = mb_seconds_now();
            mb_project_samples(setup->projector, row, (size_t)t.w * kk, wk->hits, wk->hit, &c->projection.rays,
                               &c->projected);
            c->projection.seconds += mb_seconds_now() - t0;
        }
        if (job->footprint) {
            double t0 = mb_seconds_now();
            memset(wk->fp_hit, 0, (size_t)t.w * fn);
            mb_project_samples(setup->projector, fp_row, (size_t)t.w * fn, wk->fp_hits, wk->fp_hit,
                               &c->footprint.rays, &c->projected);
            c->footprint.seconds += mb_seconds_now() - t0;
        }
        /* Refinement: each pass that reads the footprint and can tell looks at every texel's
         * first positions; a texel any of them finds unsure takes the further positions. */
        for (int tx = 0; fe && tx < t.w; ++tx) {
            mb_pass_texel texel = {row_texel + (size_t)tx, t.x0 + tx, t.y0 + ty, tx, ty};
            uint32_t total = 0;
            for (int p = 0; p < job->pass_count; ++p) {
                const mb_pass *pass = job->passes[p].pass;
                if (!pass->refine || !(job->passes[p].inputs & MB_INPUT_FOOTPRINT))
                    continue;
                double t0 = mb_seconds_now();
                pass->begin(&wk->runs[p], &texel);
                accumulate_texel(job, pass, &wk->runs[p], &texel, fp_row, wk->fp_hits, wk->fp_hit, fn, wk, 0, 0, 1);
                const uint32_t want = pass->refine(&wk->runs[p], &texel);
                total = want > total ? want : total;
                c->passes[p].seconds += mb_seconds_now() - t0;
            }
            total = total > fn + fe ? fn + fe : total;
            wk->rf_total[tx] = total > fn ? total : 0;
            if (!wk->rf_total[tx])
                continue;
            double t0 = mb_seconds_now();
            const size_t at = (size_t)tx * fe;
            mb_footprint_refined_texel(setup->footprint, setup->low, setup->bins, tile, t.x0 + tx, t.y0 + ty, total,
                                       wk->rf_offsets, wk->rf_samples + at);
            memset(wk->rf_hit + at, 0, total - fn);
            mb_project_samples(setup->projector, wk->rf_samples + at, total - fn, wk->rf_hits + at, wk->rf_hit + at,
                               &c->footprint.rays, &c->projected);
            c->footprint.seconds += mb_seconds_now() - t0;
        }
        for (int tx = 0; tx < t.w; ++tx) {
            int covered = 0, hits = 0, fp_hits = 0;
            for (uint32_t j = 0; j < kk; ++j) {
                covered |= row[(size_t)tx * kk + j].triangle != MB_NO_TRIANGLE;
                hits |= wk->hit[(size_t)tx * kk + j];
            }
            for (uint32_t j = 0; j < fn; ++j)
                fp_hits |= wk->fp_hit[(size_t)tx * fn + j];
            /* A miss is the projection's; without it, the footprint's. */
            int missed = covered && (job->project ? !hits : job->footprint && !fp_hits);
            job->coverage[row_texel + (size_t)tx] = (uint8_t)covered;
            job->miss[row_texel + (size_t)tx] = (uint8_t)missed;
            c->covered += (uint64_t)covered;
            c->miss += (uint64_t)missed;
            c->projection.texels += (uint64_t)(job->project && hits);
            c->footprint.texels += (uint64_t)fp_hits;
            if (job->guides)
                mb_denoise_guides_texel(job->guides, row_texel + (size_t)tx, row + (size_t)tx * kk,
                                        wk->hits + (size_t)tx * kk, wk->hit + (size_t)tx * kk, kk);
        }
        for (int p = 0; p < job->pass_count; ++p) {
            const planned_pass *pp = &job->passes[p];
            const mb_pass *pass = pp->pass;
            const int reads_fp = (pp->inputs & MB_INPUT_FOOTPRINT) != 0;
            const int reads_hits = reads_fp || (pp->inputs & MB_INPUT_PROJECTION) != 0;
            /* The positions the pass reads: the footprint's or the K x K sub-positions. */
            const mb_texel_sample *positions = reads_fp ? fp_row : row;
            const mb_surface_hit *hit_of = reads_fp ? wk->fp_hits : wk->hits;
            const uint8_t *found = reads_fp ? wk->fp_hit : wk->hit;
            const uint32_t n = reads_fp ? fn : kk;
            mb_pass_run *run = &wk->runs[p];
            double t0 = mb_seconds_now();
            uint64_t texels = 0;
            run->rays = 0;
            memset(&run->projections, 0, sizeof run->projections);
            for (int tx = 0; tx < t.w; ++tx) {
                mb_pass_texel texel = {row_texel + (size_t)tx, t.x0 + tx, t.y0 + ty, tx, ty};
                const uint32_t extra = reads_fp && fe && wk->rf_total[tx] ? wk->rf_total[tx] - fn : 0;
                pass->begin(run, &texel);
                accumulate_texel(job, pass, run, &texel, positions, hit_of, found, n, wk, extra, fe, reads_hits);
                int got = pass->end(run, &texel);
                texels += (uint64_t)got;
                if (pp->valid)
                    pp->valid[texel.index] = (uint8_t)got;
            }
            if (pass->row_end)
                pass->row_end(run);
            c->passes[p].texels += texels;
            c->passes[p].rays += run->rays;
            projection_tally_add(&c->projected, &run->projections);
            c->passes[p].seconds += mb_seconds_now() - t0;
        }
    }
}

static void counts_add(bake_counts *sum, const bake_counts *c, int pass_count)
{
    sum->covered += c->covered, sum->miss += c->miss, sum->overlap += c->overlap;
    projection_tally_add(&sum->projected, &c->projected);
    sum->projection.rays += c->projection.rays;
    sum->projection.texels += c->projection.texels;
    sum->projection.seconds += c->projection.seconds;
    sum->footprint.rays += c->footprint.rays;
    sum->footprint.texels += c->footprint.texels;
    sum->footprint.seconds += c->footprint.seconds;
    for (int p = 0; p < pass_count; ++p) {
        sum->passes[p].rays += c->passes[p].rays;
        sum->passes[p].texels += c->passes[p].texels;
        sum->passes[p].seconds += c->passes[p].seconds;
    }
}

/* Appends the passes-table row of an input the tile loop produces (projection, footprint);
 * its rays are projection rays. */
static void input_row(mb_bake_stats *st, const char *name, const pass_tally *t)
{
    mb_pass_stats *ps = &st->passes[st->pass_count++];
    ps->name = name;
    ps->rays = t->rays;
    ps->texels = t->texels;
    ps->seconds = t->seconds;
    st->rays_projection += t->rays;
}

/* Tile t's shard: interleaved, so dense and empty atlas regions spread over every shard. */
static int shard_of_tile(int tile, int shard_count)
{
    return shard_count > 0 ? tile % shard_count + 1 : 1;
}

/* Runs every tile; tiles are independent, each writes only its own texels. */
static mb_result bake_tiles(const bake_job *job, int threads, const mb_bake_options *opts, bake_counts *sum,
                            mb_error *err)
{
    const mb_raster_bins *bins = job->setup->bins;
    const int tile_count = bins->tiles_x * bins->tiles_y;
    /* The largest tile, not tile_size squared: a tile never extends past the image. */
    const size_t tw = (size_t)(bins->tile_size < bins->width ? bins->tile_size : bins->width);
    const size_t th = (size_t)(bins->tile_size < bins->height ? bins->tile_size : bins->height);
    mb_throttle thr;
    mb_throttle_start(&thr, opts->progress, opts->progress_user, "bake");
    mb_throttle_report(&thr, 0, 1);
    atomic_int done, failed, cancelled;
    atomic_init(&done, 0);
    atomic_init(&failed, 0);
    atomic_init(&cancelled, 0);
    memset(sum, 0, sizeof *sum);

#pragma omp parallel num_threads(threads)
    {
#ifdef MB_HAVE_MXCSR
        /* Denormals make traversal slow; restore the caller's mode afterwards. */
        unsigned int csr = _mm_getcsr();
        _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
        _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
#endif
        worker wk;
        if (!worker_alloc(&wk, job, tw, th))
            atomic_store(&failed, 1);
        bake_counts mine;
        memset(&mine, 0, sizeof mine);
#pragma omp for schedule(dynamic, 1)
        for (int tile = 0; tile < tile_count; ++tile) {
            if (atomic_load(&failed) || atomic_load(&cancelled) ||
                shard_of_tile(tile, job->shard_count) != job->shard_index)
                continue;
            if (opts->cancel && opts->cancel(opts->cancel_user)) {
                atomic_store(&cancelled, 1);
                continue;
            }
            bake_tile(job, tile, &wk, &mine);
            int d = atomic_fetch_add(&done, 1) + 1;
            mb_throttle_report(&thr, (double)d / job->tiles_baked, 0);
        }
#pragma omp critical(mb_bake_counts)
        counts_add(sum, &mine, job->pass_count);
        worker_free(&wk, job->pass_count);
#ifdef MB_HAVE_MXCSR
        _mm_setcsr(csr);
#endif
    }
    if (atomic_load(&failed))
        return mb_error_set(err, MB_ERR_NOMEM, "bake: out of memory for the tile buffers (%zux%zu texels)", tw, th);
    if (atomic_load(&cancelled))
        return mb_error_set(err, MB_ERR_FAILED, "bake: cancelled");
    mb_throttle_report(&thr, 1, 1);
    return MB_OK;
}

/* Pads the planes of `signals` with validity `valid` (in place). */
static mb_result pad_group(mb_bake_result *out, mb_signal_set signals, const uint8_t *valid, int padding,
                           mb_error *err)
{
    float *planes[MB_SIG_COUNT];
    int count = 0;
    for (int s = 0; s < MB_SIG_COUNT; ++s)
        if ((signals & MB_SIGNAL_BIT(s)) && out->signals[s])
            planes[count++] = out->signals[s];
    const size_t texels = (size_t)out->width * (size_t)out->height;
    int any_valid = 0;
    for (size_t i = 0; i < texels && !any_valid; ++i)
        any_valid = valid[i] != 0;
    /* Without a valid texel none is within reach of one: all keep the neutral value, also for
     * infinite padding. */
    if (!count || !any_valid)
        return MB_OK;
    return mb_dilate(planes, count, valid, out->width, out->height, padding, err);
}

mb_result mb_bake_pad(mb_bake_result *out, mb_progress_fn progress, void *progress_user, mb_error *err)
{
    mb_bake_stats *st = &out->stats;
    if (st->padding == MB_PADDING_NONE)
        return MB_OK;
    mb_signal_set by_projection = st->signals;
    for (int g = 0; g < out->valid_count; ++g)
        by_projection &= ~out->valid_signals[g];
    double t0 = mb_seconds_now();
    mb_throttle thr;
    mb_throttle_start(&thr, progress, progress_user, "padding");
    mb_throttle_report(&thr, 0, 1);
    mb_result r = MB_OK;
    if (by_projection) {
        const size_t texels = (size_t)st->texels;
        uint8_t *valid = malloc(texels);
        if (!valid)
            return mb_error_set(err, MB_ERR_NOMEM, "bake: out of memory for the padding mask");
        for (size_t i = 0; i < texels; ++i)
            valid[i] = out->coverage[i] && !out->miss[i];
        r = pad_group(out, by_projection, valid, st->padding, err);
        free(valid);
    }
    for (int g = 0; r == MB_OK && g < out->valid_count; ++g)
        r = pad_group(out, out->valid_signals[g], out->valid[g], st->padding, err);
    if (r != MB_OK)
        return r;
    mb_throttle_report(&thr, 1, 1);
    st->seconds_padding = mb_seconds_now() - t0;
    return MB_OK;
}

int mb_bake_shard_of_texel(const mb_bake_stats *st, int x, int y)
{
    const int ts = st->tile_size > 0 ? st->tile_size : 64;
    const int tiles_x = (st->width + ts - 1) / ts;
    return shard_of_tile((y / ts) * tiles_x + x / ts, st->shard_count);
}

mb_result mb_bake_shard_init(mb_bake_result *dst, const mb_bake_result *part, mb_error *err)
{
    const size_t texels = (size_t)part->width * (size_t)part->height;
    memset(dst, 0, sizeof *dst);
    dst->width = part->width, dst->height = part->height;
    dst->stats = part->stats;
    int ok = (dst->coverage = calloc(texels, 1)) != NULL && (dst->miss = calloc(texels, 1)) != NULL;
    for (int s = 0; s < MB_SIG_COUNT; ++s)
        if (part->signals[s])
            ok &= (dst->signals[s] = calloc(texels, sizeof(float))) != NULL;
    if (part->ao_rays)
        ok &= (dst->ao_rays = calloc(texels, sizeof(float))) != NULL &&
              (dst->ao_error = calloc(texels, sizeof(float))) != NULL;
    dst->valid_count = part->valid_count;
    for (int g = 0; g < part->valid_count; ++g) {
        dst->valid_signals[g] = part->valid_signals[g];
        ok &= (dst->valid[g] = calloc(texels, 1)) != NULL;
    }
    if (ok)
        return MB_OK;
    mb_bake_result_free(dst);
    return mb_error_set(err, MB_ERR_NOMEM, "shard merge: out of memory for %dx%d planes", part->width, part->height);
}

mb_result mb_bake_shard_merge(mb_bake_result *dst, const mb_bake_result *part, mb_error *err)
{
    const mb_bake_stats *ps = &part->stats;
    int same = dst->width == part->width && dst->height == part->height && dst->valid_count == part->valid_count &&
               !dst->ao_rays == !part->ao_rays && !dst->ao_error == !part->ao_error && dst->coverage &&
               dst->miss && part->coverage && part->miss;
    for (int s = 0; s < MB_SIG_COUNT; ++s)
        same &= !dst->signals[s] == !part->signals[s];
    for (int g = 0; g < part->valid_count; ++g)
        same &= dst->valid_signals[g] == part->valid_signals[g] && dst->valid[g] && part->valid[g];
    if (!same)
        return mb_error_set(err, MB_ERR_INPUT, "shard merge: the part's size, signals or validity differ");
    const int K = ps->shard_index;
    for (int y = 0; y < part->height; ++y)
        for (int x = 0; x < part->width; ++x) {
            if (mb_bake_shard_of_texel(ps, x, y) != (ps->shard_count ? K : 1))
                continue;
            const size_t i = (size_t)y * (size_t)part->width + (size_t)x;
            for (int s = 0; s < MB_SIG_COUNT; ++s)
                if (part->signals[s])
                    dst->signals[s][i] = part->signals[s][i];
            dst->coverage[i] = part->coverage[i];
            dst->miss[i] = part->miss[i];
            for (int g = 0; g < part->valid_count; ++g)
                dst->valid[g][i] = part->valid[g][i];
            if (part->ao_rays)
                dst->ao_rays[i] = part->ao_rays[i], dst->ao_error[i] = part->ao_error[i];
        }
    return MB_OK;
}

/* Filters the denoised signals of an unpadded result where the projection hit, and records the
 * cost as the "denoise" entry of the passes: one set of the signals AO's values weigh (AO first),
 * and one set for each signal weighed by its own (setup->variance holds its estimate's). The
 * planes are the setup's (a unit vector's components that were not requested are there as
 * scratch planes), so a unit vector is filtered and renormalised whole. */
static mb_result denoise_planes(mb_bake_result *out, const mb_bake_setup *setup, mb_signal_set denoised,
                                mb_denoise_guides *guides, const mb_mesh *low, mb_error *err)
{
    mb_bake_stats *st = &out->stats;
    float *const *planes_of = setup->planes;
    const size_t texels = (size_t)st->texels;
    int table_count;
    const mb_pass *const *table = mb_pass_table(&table_count);
    for (int p = 0; p < table_count; ++p)
        if (table[p]->denoised_unit_vector && (denoised & table[p]->denoised))
            denoised |= table[p]->denoised;
    mb_denoise_set sets[MB_DENOISE_MAX_SETS];
    int set_count = 0;
    memset(sets, 0, sizeof sets);
    if (denoised & MB_SIGNAL_BIT(MB_SIG_AO)) {
        mb_denoise_set *by_ao = &sets[set_count++];
        by_ao->planes[by_ao->count++] = planes_of[MB_SIG_AO];
        for (int s = 0; s < MB_SIG_COUNT && by_ao->count < 8; ++s)
            if (s != MB_SIG_AO && (denoised & MB_SIGNAL_BIT(s)) && planes_of[s] && !setup->variance[s])
                by_ao->planes[by_ao->count++] = planes_of[s];
    }
    for (int s = 0; s < MB_SIG_COUNT && set_count < MB_DENOISE_MAX_SETS; ++s)
        if ((denoised & MB_SIGNAL_BIT(s)) && planes_of[s] && setup->variance[s]) {
            mb_denoise_set *own = &sets[set_count++];
            own->planes[own->count++] = planes_of[s];
            own->variance = setup->variance[s];
        }
    uint8_t *valid = malloc(texels);
    if (!valid)
        return mb_error_set(err, MB_ERR_NOMEM, "bake: out of memory for the denoiser's mask");
    uint64_t filtered = 0;
    for (size_t i = 0; i < texels; ++i) {
        valid[i] = out->coverage[i] && !out->miss[i];
        filtered += valid[i];
    }
    double t0 = mb_seconds_now();
    mb_result r = mb_denoise_run(sets, set_count, valid, out->ao_rays, st->samples, guides, low, NULL, st->threads,
                                 err);
    for (int p = 0; r == MB_OK && p < table_count; ++p)
        if (table[p]->denoised_unit_vector && (denoised & table[p]->denoised)) {
            float *xyz[3] = {NULL, NULL, NULL};
            int c = 0;
            for (int s = 0; s < MB_SIG_COUNT && c < 3; ++s)
                if (table[p]->denoised & MB_SIGNAL_BIT(s))
                    xyz[c++] = planes_of[s];
            if (c == 3 && xyz[0] && xyz[1] && xyz[2])
                mb_denoise_renormalize(xyz, valid, texels);
        }
    free(valid);
    st->seconds_denoise = mb_seconds_now() - t0;
    if (r == MB_OK && st->pass_count < MB_MAX_PASSES) {
        mb_pass_stats *ps = &st->passes[st->pass_count++];
        ps->name = MB_DENOISE_PASS_NAME;
        ps->rays = 0;
        ps->texels = filtered;
        ps->seconds = st->seconds_denoise * st->threads; /* as the passes count: thread-seconds */
    }
    return r;
}

mb_result mb_bake(const mb_mesh *low, const mb_mesh *high, const mb_bake_options *opts,
                  mb_bake_result *out, mb_error *err)
{
    mb_bake_options defaults;
    memset(&defaults, 0, sizeof defaults);
    if (!opts)
        opts = &defaults;
    if (!out)
        return mb_error_set(err, MB_ERR_USAGE, "bake: no result struct");
    memset(out, 0, sizeof *out);
    if (!low)
        return mb_error_set(err, MB_ERR_USAGE, "bake: no low poly");
    mb_result r = mb_mesh_validate(low, "low poly", 1, err);
    if (r != MB_OK)
        return r;
    mb_bake_stats *st = &out->stats;
    if ((r = mb_bake_resolve_options(opts, st, err)) != MB_OK)
        return r;
    int flags[MB_MAX_PASSES];
    const uint32_t reads = mb_pass_select(st, flags);
    const int needs_high = (reads & MB_INPUT_HIGH) != 0;
    if (needs_high) {
        if (!high)
            return mb_error_set(err, MB_ERR_USAGE, "bake: the requested signals need a high poly");
        if ((r = mb_mesh_validate(high, "high poly", 0, err)) != MB_OK)
            return r;
        if (opts->cage && (r = mb_cage_check(low, opts->cage, err)) != MB_OK)
            return r;
    } else {
        high = NULL; /* never read */
    }
    double lo[3], hi[3];
    double low_diag = mb_mesh_bounds(low, lo, hi);
    double high_diag = high ? mb_mesh_bounds(high, lo, hi) : 0;
    st->ao_distance = opts->ao_distance > 0 ? opts->ao_distance : 0.1 * high_diag;
    st->ray_front = opts->ray_front > 0 ? opts->ray_front : 0.05 * low_diag;
    st->ray_back = opts->ray_back > 0 ? opts->ray_back : 0.05 * low_diag;
    if (st->signals & mb_pass_thickness.writes)
        st->thickness_distance = opts->thickness_distance > 0 ? opts->thickness_distance : 0.1 * high_diag;
    if (high && (st->signals & mb_pass_position.writes)) {
        double largest = 0;
        for (int c = 0; c < 3; ++c)
            largest = hi[c] - lo[c] > largest ? hi[c] - lo[c] : largest;
        if (!(largest > 0))
            largest = 1; /* a point */
        for (int c = 0; c < 3; ++c) {
            const int flat = !(hi[c] > lo[c]);
            st->position_min[c] = flat ? lo[c] - 0.5 * largest : lo[c];
            st->position_max[c] = flat ? lo[c] + 0.5 * largest : hi[c];
        }
    }

    const int W = st->width, H = st->height;
    const size_t texels = (size_t)st->texels;
    out->width = W;
    out->height = H;
    mb_scene own_scene; /* built here unless opts->scene gives one */
    memset(&own_scene, 0, sizeof own_scene);
    const mb_scene *scene = &own_scene;
    mb_raster_bins bins;
    memset(&bins, 0, sizeof bins);
    float *low_normals = NULL;
    mb_bake_setup setup;
    mb_bake_textures textures = {opts->textures, NULL, NULL, 0};
    memset(&setup, 0, sizeof setup);
    bake_job job;
    memset(&job, 0, sizeof job);
    mb_denoise_guides guides;
    memset(&guides, 0, sizeof guides);
    mb_signal_set denoised = 0; /* the baked signals the denoiser filters */
    float *bent_scratch[3] = {NULL, NULL, NULL};

    out->coverage = calloc(texels, 1);
    out->miss = calloc(texels, 1);
    int planes_ok = 1;
    for (int s = 0; s < MB_SIG_COUNT; ++s)
        if (st->signals & MB_SIGNAL_BIT(s))
            planes_ok &= (out->signals[s] = malloc(texels * sizeof(float))) != NULL;
    /* Adaptive AO's per-texel diagnostics, when the ao pass runs (it writes the AO signal). */
    if ((st->signals & mb_pass_ao.writes) && st->ao_error > 0) {
        planes_ok &= (out->ao_rays = calloc(texels, sizeof(float))) != NULL;
        planes_ok &= (out->ao_error = calloc(texels, sizeof(float))) != NULL;
    }
    if (!out->coverage || !out->miss || !planes_ok) {
        r = mb_error_set(err, MB_ERR_NOMEM, "bake: out of memory for %dx%d output planes", W, H);
        goto done;
    }
    if (needs_high) {
        double t0 = mb_seconds_now();
        if (opts->scene) { /* a shared scene: its build is not this bake's */
            if (opts->scene->scene.mesh != high || !mb_bake_options_same_scene(&opts->scene->shape, opts)) {
                r = mb_error_set(err, MB_ERR_USAGE, "bake: the given scene was built from another high poly or "
                                 "for another floor or BVH build");
                goto done;
            }
            scene = &opts->scene->scene;
        } else {
            mb_scene_options so;
            mb_scene_options_of_bake(opts, st->threads, &so);
            if ((r = mb_scene_create(&own_scene, high, &so, err)) != MB_OK ||
                (r = mb_scene_build(&own_scene, err)) != MB_OK)
                goto done;
            st->seconds_scene_build = mb_seconds_now() - t0;
        }
        st->scene_built = 1;
        low_normals = malloc(3 * low->vertex_count * sizeof(float));
        if (!low_normals) {
            r = mb_error_set(err, MB_ERR_NOMEM, "bake: out of memory for low-poly normals");
            goto done;
        }
        if ((r = mb_mesh_welded_normals(low, low_normals, err)) != MB_OK)
            goto done;
        if (opts->cage)
            st->cage_vertices_not_enclosing = mb_cage_vertices_not_enclosing(low, opts->cage, low_normals);
    }

    double t_bake = mb_seconds_now();
    if ((r = mb_raster_bins_build_wrap(low, W, H, st->tile_size, st->uv_wrap, &bins, err)) != MB_OK)
        goto done;
    st->uv_clipped_triangles = bins.clipped_triangles;
    mb_sampler sampler;
    mb_sampler_init(&sampler, st->sampler, st->seed);
    mb_projector projector = {scene, low, low_normals, opts->cage, (float)st->ray_front, (float)st->ray_back,
                              st->backface, st->projection, opts->projection_groups, opts->projection_group};
    mb_ao_tracer tracer = {scene, &sampler, (float)st->ao_distance};
    mb_footprint footprint;
    /* The default count refines where the texel spreads; a given count is that count everywhere. */
    mb_footprint_init(&footprint, st->seed, (uint32_t)st->footprint_samples, !st->footprint_everywhere);
    setup.low = low;
    setup.high = high;
    setup.opts = opts;
    setup.resolved = st;
    setup.bins = &bins;
    setup.projector = &projector;
    setup.tracer = &tracer;
    setup.footprint = &footprint;
    setup.textures = &textures;
    setup.signals = st->signals;
    memcpy(setup.planes, out->signals, sizeof setup.planes);
    /* The ao pass hands each texel's bent direction to the bent-normal pass in the three
     * bent-normal planes: a request of some of them bakes the others into scratch planes. */
    if (st->signals & mb_pass_bent_normal.writes)
        for (int c = 0; c < 3; ++c)
            if (!setup.planes[MB_SIG_BENT_NORMAL_X + c] &&
                !(setup.planes[MB_SIG_BENT_NORMAL_X + c] = bent_scratch[c] = malloc(texels * sizeof(float)))) {
                r = mb_error_set(err, MB_ERR_NOMEM, "bake: out of memory for %dx%d bent-normal planes", W, H);
                goto done;
            }
    setup.ao_rays = out->ao_rays;
    setup.ao_error = out->ao_error;
    job.setup = &setup;
    job.width = W;
    job.supersample = st->supersample;
    job.coverage = out->coverage;
    job.miss = out->miss;
    job.shard_count = st->shard_count;
    job.shard_index = st->shard_count ? st->shard_index : 1;
    st->tiles_total = bins.tiles_x * bins.tiles_y;
    for (int t = 0; t < st->tiles_total; ++t)
        st->tiles_baked += shard_of_tile(t, job.shard_count) == job.shard_index;
    job.tiles_baked = st->tiles_baked;

    /* The planned passes, in table order; each prepared once (timed as its own). */
    int table_count;
    const mb_pass *const *table = mb_pass_table(&table_count);
    double prepare_seconds[MB_MAX_PASSES] = {0};
    const size_t tw = (size_t)(st->tile_size < W ? st->tile_size : W);
    const size_t th = (size_t)(st->tile_size < H ? st->tile_size : H);
    for (int i = 0; i < table_count; ++i) {
        if (!flags[i])
            continue;
        if (table[i]->provides & MB_INPUT_PROJECTION) {
            job.project = 1;
            continue;
        }
        if (table[i]->provides & MB_INPUT_FOOTPRINT) {
            job.footprint = 1;
            continue;
        }
        planned_pass *pp = &job.passes[job.pass_count++];
        pp->pass = table[i];
        pp->inputs = mb_pass_inputs(table[i], st);
        double t0 = mb_seconds_now();
        if (table[i]->prepare && (r = table[i]->prepare(&setup, &pp->data, err)) != MB_OK)
            goto done;
        prepare_seconds[job.pass_count - 1] = mb_seconds_now() - t0;
        pp->scratch = table[i]->scratch_size ? table[i]->scratch_size(&setup, (int)tw, (int)th) : 0;
        if (!(pp->inputs & MB_INPUT_PROJECTION) && !(pp->valid = malloc(texels))) {
            r = mb_error_set(err, MB_ERR_NOMEM, "bake: out of memory for %s's validity", table[i]->name);
            goto done;
        }
    }
    if (st->backface == MB_BACKFACE_AUTO)
        st->inside_out_triangles = scene->inside_out_count;
    int reads_shading = 0;
    for (int p = 0; p < job.pass_count; ++p)
        reads_shading |= job.passes[p].pass->shading_normal;
    if (reads_shading && high && (r = mb_normal_map_open(&setup, &job.normal_map, err)) != MB_OK)
        goto done;
    denoised = job.project ? mb_denoised_signals(st, flags) : 0;
    if (!denoised)
        st->denoise = MB_DENOISE_OFF; /* nothing it filters was baked */
    if (denoised) {
        if ((r = mb_denoise_guides_alloc(&guides, W, H, err)) != MB_OK)
            goto done;
        job.guides = &guides;
        for (int p = 0; p < job.pass_count; ++p)
            for (int s = 0; s < MB_SIG_COUNT; ++s)
                if (job.passes[p].pass->denoise_weights == MB_DENOISE_BY_OWN &&
                    (job.passes[p].pass->denoised & denoised & MB_SIGNAL_BIT(s)) &&
                    !(setup.variance[s] = calloc(texels, sizeof(float)))) {
                    r = mb_error_set(err, MB_ERR_NOMEM, "bake: out of memory for the denoiser's variance");
                    goto done;
                }
    }

    bake_counts counts;
    r = bake_tiles(&job, st->threads, opts, &counts, err);
    if (r == MB_OK && scene->device_error[0])
        r = mb_error_set(err, MB_ERR_FAILED, "embree: tracing failed: %s", scene->device_error);
    st->seconds_bake = mb_seconds_now() - t_bake;
    if (r != MB_OK)
        goto done;
    st->covered_texels = counts.covered;
    st->miss_texels = counts.miss;
    st->overlap_texels = counts.overlap;
    st->projection_samples = counts.projected.samples;
    st->projection_hits = counts.projected.met;
    st->backface_hits = counts.projected.backfacing;
    st->outside_in_disagreements = counts.projected.outside_in_differs;
    if (out->signals[MB_SIG_AO]) /* black blobs: what a layered high poly bakes under the wrong rule */
        for (size_t i = 0; i < texels; ++i)
            st->ao_zero_texels += (uint64_t)(out->coverage[i] && !out->miss[i] && out->signals[MB_SIG_AO][i] == 0.0f);
    /* The inputs' rows, each ray once, here: the passes that read their hits trace none. */
    if (job.project)
        input_row(st, mb_pass_projection.name, &counts.projection);
    if (job.footprint)
        input_row(st, mb_pass_footprint.name, &counts.footprint);
    for (int p = 0; p < job.pass_count; ++p) {
        mb_pass_stats *ps = &st->passes[st->pass_count++];
        ps->name = job.passes[p].pass->name;
        ps->rays = counts.passes[p].rays;
        ps->texels = counts.passes[p].texels;
        ps->seconds = counts.passes[p].seconds + prepare_seconds[p];
        switch (job.passes[p].pass->rays_tally) {
        case MB_RAYS_AO: st->rays_ao += ps->rays; break;
        case MB_RAYS_THICKNESS: st->rays_thickness += ps->rays; break;
        default: st->rays_projection += ps->rays; break;
        }
    }
    r = mb_normal_map_finish(&setup, job.normal_map, err);
    for (int p = 0; p < job.pass_count && r == MB_OK; ++p)
        if (job.passes[p].pass->finish)
            r = job.passes[p].pass->finish(&setup, job.passes[p].data, out->coverage, out->miss, st, err);
    if (r != MB_OK)
        goto done;
    for (int p = 0; p < job.pass_count; ++p)
        if (job.passes[p].valid) {
            out->valid_signals[out->valid_count] = job.passes[p].pass->writes & st->signals;
            out->valid[out->valid_count++] = job.passes[p].valid; /* the result owns it now */
            job.passes[p].valid = NULL;
        }
    if (job.guides) {
        mb_scene_free(&own_scene); /* tracing is over */
        if ((r = denoise_planes(out, &setup, denoised, &guides, low, err)) != MB_OK)
            goto done;
    }
    if (!st->shard_count) {
        mb_scene_free(&own_scene); /* tracing is over: padding's peak need not hold the BVH too */
        r = mb_bake_pad(out, opts->progress, opts->progress_user, err);
        for (int g = 0; g < out->valid_count; ++g)
            free(out->valid[g]), out->valid[g] = NULL;
        out->valid_count = 0;
    }

done:
    for (int p = 0; p < job.pass_count; ++p) {
        if (job.passes[p].pass->release)
            job.passes[p].pass->release(job.passes[p].data);
        free(job.passes[p].valid);
    }
    mb_normal_map_free(job.normal_map);
    mb_texture_system_free(textures.owned);
    free(textures.decoded);
    mb_raster_bins_free(&bins);
    mb_scene_free(&own_scene);
    mb_denoise_guides_free(&guides);
    for (int s = 0; s < MB_SIG_COUNT; ++s)
        free(setup.variance[s]);
    free(low_normals);
    for (int c = 0; c < 3; ++c)
        free(bent_scratch[c]);
    if (r != MB_OK)
        mb_bake_result_free(out);
    return r;
}

void mb_bake_result_free(mb_bake_result *result)
{
    if (!result)
        return;
    for (int s = 0; s < MB_SIG_COUNT; ++s)
        free(result->signals[s]);
    free(result->coverage);
    free(result->miss);
    free(result->ao_rays);
    free(result->ao_error);
    for (int g = 0; g < result->valid_count; ++g)
        free(result->valid[g]);
    memset(result, 0, sizeof *result);
}
