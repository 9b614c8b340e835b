/* bake_adaptive_rows.c - the row-wise adaptive trace (mb_adaptive_trace_row, what the ao pass
 * runs) against the texel-by-texel one (mb_adaptive_trace_texel): rays, open rays and
 * half-width of every texel bit-identical, for both progressive samplers, several targets and
 * sample ranges, texels of 0 to 16 hits, and any grouping of the texels into rows.
 *
 * The texels are real: hits on the well fixture's triangles (floor, walls, rim) at hashed
 * barycentrics, traced against its scene, so the texels stop after different batch counts (asserted, or the
 * comparison would prove little). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "bake/adaptive.h"
#include "bake/project.h"
#include "bake/sampler.h"
#include "bake/scene.h"
#include "fixtures/fixtures.h"
#include "maskbake.h"
#include "test_util.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { TEXELS = 300, MAX_HITS = 16 };

/* Hits per texel: 0 to 5 cycling, every 25th texel 16 (a 4x4 supersampled texel). */
static uint32_t hits_of(uint32_t k) { return k % 25 == 24 ? MAX_HITS : k % 6; }

static void test_rows_match_texels(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_well(1.0, 1.0, 64, &low, &high, &err), &err);
    mb_scene scene;
    memset(&scene, 0, sizeof scene);
    mb_scene_options so = {.threads = 2};
    mb_test_check(mb_scene_create(&scene, &high, &so, &err), &err);
    mb_test_check(mb_scene_build(&scene, &err), &err);
    double lo[3], hi[3];
    const float distance = (float)mb_mesh_bounds(&high, lo, hi);

    mb_surface_hit *hits = malloc((size_t)TEXELS * MAX_HITS * sizeof *hits);
    const mb_surface_hit **hit_ptrs = malloc((size_t)TEXELS * MAX_HITS * sizeof *hit_ptrs);
    mb_adaptive_row_texel *row = malloc(TEXELS * sizeof *row);
    mb_adaptive_texel *by_texel = malloc(TEXELS * sizeof *by_texel), *by_row = malloc(TEXELS * sizeof *by_row);
    size_t run_cap = 0;
    for (uint32_t k = 0; k < TEXELS; ++k)
        run_cap += MB_ADAPTIVE_BATCH_RUNS(hits_of(k));
    mb_ao_run *runs = malloc(run_cap * sizeof *runs);
    uint32_t *open = malloc(run_cap * sizeof *open);
    uint8_t *block = malloc(run_cap);
    assert_non_null(hits && hit_ptrs && row && by_texel && by_row && runs && open && block);
    for (uint32_t i = 0; i < TEXELS * MAX_HITS; ++i) {
        uint64_t h = mb_hash4(7, i, 0, 0);
        uint32_t tri = (uint32_t)(h % high.triangle_count);
        float u = (float)((h >> 32 & 0xffff) / 65536.0), v = (float)((h >> 48) / 65536.0);
        if (u + v > 1)
            u = 1 - u, v = 1 - v;
        mb_surface_hit_from_triangle(&scene, tri, u, v, &hits[i]);
        hit_ptrs[i] = &hits[i];
    }

    const struct { mb_sampler_kind kind; double target; int lo, hi; } cases[] = {
        {MB_SAMPLER_SOBOL, 0.07, 16, 1024}, {MB_SAMPLER_SOBOL, 0.02, 8, 256}, {MB_SAMPLER_RANDOM, 0.05, 16, 512}};
    const uint32_t row_sizes[] = {TEXELS, 1, 7, 64};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; ++c) {
        mb_sampler smp;
        mb_sampler_init(&smp, cases[c].kind, 11 + c);
        mb_ao_tracer tracer = {&scene, &smp, distance};
        mb_adaptive a;
        mb_test_check(mb_adaptive_init(&a, cases[c].target, cases[c].lo, cases[c].hi, cases[c].kind, &err), &err);
        uint32_t fewest = UINT32_MAX, most = 0, mixed = 0;
        for (uint32_t k = 0; k < TEXELS; ++k) {
            mb_surface_hit texel_hits[MAX_HITS];
            for (uint32_t j = 0; j < hits_of(k); ++j)
                texel_hits[j] = hits[k * MAX_HITS + j];
            mb_adaptive_trace_texel(&a, &tracer, texel_hits, hits_of(k), 1000 + k, &by_texel[k]);
            if (hits_of(k)) {
                fewest = by_texel[k].rays < fewest ? by_texel[k].rays : fewest;
                most = by_texel[k].rays > most ? by_texel[k].rays : most;
                mixed += by_texel[k].open > 0 && by_texel[k].open < by_texel[k].rays;
            }
        }
        print_message("case %zu: rays %u..%u, %u mixed\n", c, fewest, most, mixed);
        /* The texels stop at different batches, and some see both open and blocked rays. */
        assert_true(most >= 4 * fewest);
        assert_true(mixed >= TEXELS / 2);
        for (size_t g = 0; g < sizeof row_sizes / sizeof row_sizes[0]; ++g) {
            memset(by_row, 0xa5, TEXELS * sizeof *by_row);
            for (uint32_t k0 = 0; k0 < TEXELS; k0 += row_sizes[g]) {
                uint32_t n = TEXELS - k0 < row_sizes[g] ? TEXELS - k0 : row_sizes[g];
                for (uint32_t k = k0; k < k0 + n; ++k)
                    row[k] = (mb_adaptive_row_texel){
                        .texel = 1000 + k, .hits = hit_ptrs + (size_t)k * MAX_HITS, .hit_count = hits_of(k)};
                mb_adaptive_trace_row(&a, &tracer, row + k0, n, runs, open, block, by_row + k0);
            }
            for (uint32_t k = 0; k < TEXELS; ++k) {
                if (by_row[k].rays != by_texel[k].rays || by_row[k].open != by_texel[k].open ||
                    memcmp(&by_row[k].half_width, &by_texel[k].half_width, sizeof(float)) != 0)
                    fail_msg("case %zu, rows of %u, texel %u: row %u/%u rays h %.9g, texel %u/%u h %.9g", c,
                             row_sizes[g], k, by_row[k].open, by_row[k].rays, by_row[k].half_width,
                             by_texel[k].open, by_texel[k].rays, by_texel[k].half_width);
            }
        }
    }
    free(hits);
    free(hit_ptrs);
    free(row);
    free(by_texel);
    free(by_row);
    free(runs);
    free(open);
    free(block);
    mb_scene_free(&scene);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rows_match_texels),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
