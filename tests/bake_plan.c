/* bake_plan.c - the pass plan and the pass counters: for many signal sets, the plan names
 * exactly the passes the signals need, the bake runs exactly those (no scene and no high poly
 * when none reads it, zero rays in passes nobody needs), and the plan's ray estimates match the
 * rays the bake traced. Also the signal names and option checks. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "fixtures/fixtures.h"
#include "maskbake.h"
#include "test_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define BIT MB_SIGNAL_BIT

static mb_bake_options options(int size) { return mb_test_bake_options(size, 8); }

/* The two-material plane with vertex colours on the high, so every signal has its input. */
static void everything_fixture(mb_mesh *low, mb_mesh *high)
{
    mb_error err = {{0}};
    mb_test_check(mb_fixture_two_materials(low, high, &err), &err);
    high->colors = malloc(4 * high->vertex_count * sizeof(float));
    assert_non_null(high->colors);
    for (size_t i = 0; i < 4 * high->vertex_count; ++i)
        high->colors[i] = 0.25f;
}

typedef struct job {
    const char *what;
    int given;
    mb_signal_set signals;
    int supersample;
    const char *passes; /* the expected passes, in order, space-separated */
    int needs_high;
    int footprint;      /* mb_bake_options.footprint_samples (0 where not given) */
} job;

static const job jobs[] = {
    {"default (ao)", 0, 0, 1, "projection ao", 1, 0},
    {"nothing (constants only)", 1, 0, 1, "", 0, 0},
    {"low-poly material only", 1, BIT(MB_SIG_LOW_MATERIAL_METALLIC) | BIT(MB_SIG_LOW_MATERIAL_ROUGHNESS), 1,
     "low-material", 0, 0},
    {"vertex colours only", 1, BIT(MB_SIG_VERTEX_COLOR_R), 1, "projection vertex-color", 1, 0},
    {"normal map", 1, BIT(MB_SIG_NORMAL_X) | BIT(MB_SIG_NORMAL_Y) | BIT(MB_SIG_NORMAL_Z), 1,
     "projection normal", 1, 0},
    {"normal map, footprint asked for", 1, BIT(MB_SIG_NORMAL_X) | BIT(MB_SIG_NORMAL_Y) | BIT(MB_SIG_NORMAL_Z), 1,
     "footprint normal", 1, 8},
    {"ao, normal and material, footprint asked for", 1, BIT(MB_SIG_AO) | BIT(MB_SIG_NORMAL_X) |
     BIT(MB_SIG_MATERIAL_METALLIC), 2, "projection footprint ao normal material", 1, 4},
    {"curvature and cavity", 1, BIT(MB_SIG_CURVATURE) | BIT(MB_SIG_CAVITY), 1, "projection curvature", 1, 0},
    {"high material metallic", 1, BIT(MB_SIG_MATERIAL_METALLIC), 1, "projection material", 1, 0},
    {"filtered smoothness, K = 1", 1, BIT(MB_SIG_FILTERED_SMOOTHNESS), 1, "footprint normal-variance", 1, 0},
    {"normal variance, K = 4", 1, BIT(MB_SIG_NORMAL_VARIANCE), 4, "footprint normal-variance", 1, 0},
    {"ao and normal variance (both inputs)", 1, BIT(MB_SIG_AO) | BIT(MB_SIG_NORMAL_VARIANCE), 2,
     "projection footprint ao normal-variance", 1, 0},
    {"ao and low material", 1, BIT(MB_SIG_AO) | BIT(MB_SIG_LOW_MATERIAL_METALLIC), 2, "projection ao low-material", 1, 0},
    {"bent normal only (the ao pass's rays, no AO plane)", 1,
     BIT(MB_SIG_BENT_NORMAL_X) | BIT(MB_SIG_BENT_NORMAL_Y) | BIT(MB_SIG_BENT_NORMAL_Z), 1, "projection ao bent-normal", 1, 0},
    {"ao and bent normal (one set of rays)", 1, BIT(MB_SIG_AO) | BIT(MB_SIG_BENT_NORMAL_Z), 2, "projection ao bent-normal", 1, 0},
    {"thickness", 1, BIT(MB_SIG_THICKNESS), 2, "projection thickness", 1, 0},
    {"height", 1, BIT(MB_SIG_HEIGHT), 1, "projection height", 1, 0},
    {"object normal and position", 1, BIT(MB_SIG_OBJECT_NORMAL_Y) | BIT(MB_SIG_POSITION_X), 1,
     "projection object-normal position", 1, 0},
    {"id", 1, BIT(MB_SIG_ID_R) | BIT(MB_SIG_ID_G) | BIT(MB_SIG_ID_B), 2, "projection id", 1, 0},
    {"everything", 1, MB_SIGNAL_ALL, 2,
     "projection footprint ao normal normal-variance curvature vertex-color material low-material bent-normal "
     "thickness height object-normal position id", 1, 0},
    {"everything, footprint asked for", 1, MB_SIGNAL_ALL, 1,
     "projection footprint ao normal normal-variance curvature vertex-color material low-material bent-normal "
     "thickness height object-normal position id", 1, 16},
};

/* "a b c" -> names[] ; returns the count. */
static int split_names(const char *list, char names[24][32])
{
    int n = 0;
    const char *p = list;
    while (*p) {
        while (*p == ' ')
            ++p;
        if (!*p)
            break;
        size_t len = strcspn(p, " ");
        assert_true(len < 32 && n < 24);
        memcpy(names[n], p, len);
        names[n][len] = 0;
        ++n;
        p += len;
    }
    return n;
}

static const mb_pass_stats *find_stats(const mb_bake_stats *st, const char *name)
{
    for (int i = 0; i < st->pass_count; ++i)
        if (!strcmp(st->passes[i].name, name))
            return &st->passes[i];
    return NULL;
}

static void test_plans_and_counters(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0};
    everything_fixture(&low, &high);
    const int size = 16;
    for (size_t j = 0; j < sizeof jobs / sizeof jobs[0]; ++j) {
        const job *jb = &jobs[j];
        mb_bake_options o = options(size);
        o.signals_given = jb->given;
        o.signals = jb->signals;
        o.supersample = jb->supersample;
        o.footprint_samples = jb->footprint;
        const mb_signal_set requested = jb->given ? jb->signals : BIT(MB_SIG_AO);
        char names[24][32];
        int expected = split_names(jb->passes, names);

        /* The plan, without and with the low poly (which covers every texel here). */
        mb_error err = {{0}};
        mb_bake_plan plan, plan_low;
        mb_test_check(mb_bake_plan_passes(NULL, &o, &plan, &err), &err);
        mb_test_check(mb_bake_plan_passes(&low, &o, &plan_low, &err), &err);
        if (plan.pass_count != expected)
            fail_msg("%s: plan has %d passes, expected %d (%s)", jb->what, plan.pass_count, expected, jb->passes);
        assert_int_equal(plan.needs_high, jb->needs_high);
        assert_int_equal(plan.needs_scene, jb->needs_high);
        assert_int_equal(plan.signals, requested);
        assert_int_equal(plan_low.pass_count, expected);
        mb_signal_set written = 0;
        for (int i = 0; i < expected; ++i) {
            if (strcmp(plan.passes[i].name, names[i]))
                fail_msg("%s: pass %d is %s, expected %s", jb->what, i, plan.passes[i].name, names[i]);
            assert_string_equal(plan_low.passes[i].name, names[i]);
            written |= plan.passes[i].signals;
            assert_int_equal(plan.passes[i].estimated_rays, plan_low.passes[i].estimated_rays);
            assert_int_equal(plan.passes[i].traces_rays, plan.passes[i].estimated_rays > 0);
            assert_int_equal(plan.passes[i].reads_high, strcmp(names[i], "low-material") != 0);
            if (!strcmp(names[i], "projection") || !strcmp(names[i], "footprint") ||
                (!strcmp(names[i], "ao") && !(requested & BIT(MB_SIG_AO)))) {
                /* a provider that writes nothing requested: there for the signals it serves */
                assert_int_equal(plan.passes[i].signals, 0);
                assert_true(plan.passes[i].needed_by != 0);
                assert_int_equal(plan.passes[i].needed_by & ~requested, 0);
            } else if (!strcmp(names[i], "ao")) { /* its own AO, and the bent normal it feeds */
                const mb_signal_set bent = BIT(MB_SIG_BENT_NORMAL_X) | BIT(MB_SIG_BENT_NORMAL_Y) | BIT(MB_SIG_BENT_NORMAL_Z);
                assert_int_equal(plan.passes[i].needed_by, plan.passes[i].signals | (requested & bent));
            } else {
                assert_int_equal(plan.passes[i].needed_by, plan.passes[i].signals);
                assert_true(plan.passes[i].signals != 0);
            }
        }
        assert_int_equal(written, requested);

        /* The bake: high given only when the plan needs it. */
        mb_bake_result res;
        mb_test_check(mb_bake(&low, jb->needs_high ? &high : NULL, &o, &res, &err), &err);
        const mb_bake_stats *st = &res.stats;
        assert_int_equal(st->scene_built, jb->needs_high);
        assert_int_equal(st->signals, requested);
        if (st->pass_count != expected)
            fail_msg("%s: %d passes ran, expected %d", jb->what, st->pass_count, expected);
        uint64_t projection_rays = 0, ao_rays = 0, thickness_rays = 0;
        for (int i = 0; i < expected; ++i) {
            const mb_pass_stats *ps = &st->passes[i];
            assert_string_equal(ps->name, names[i]);
            /* The plane is covered everywhere and nothing misses: estimates are exact. */
            if (ps->rays != plan_low.passes[i].estimated_rays)
                fail_msg("%s: pass %s traced %llu rays, the plan estimated %llu", jb->what, ps->name,
                         (unsigned long long)ps->rays, (unsigned long long)plan_low.passes[i].estimated_rays);
            assert_int_equal(ps->texels, (uint64_t)size * size);
            assert_true(ps->seconds >= 0);
            if (!strcmp(ps->name, "ao"))
                ao_rays += ps->rays;
            else if (!strcmp(ps->name, "thickness"))
                thickness_rays += ps->rays;
            else
                projection_rays += ps->rays;
        }
        assert_int_equal(st->rays_ao, ao_rays);
        assert_int_equal(st->rays_thickness, thickness_rays);
        if (!strstr(jb->passes, "thickness"))
            assert_int_equal(st->rays_thickness, 0);
        assert_int_equal(st->rays_projection, projection_rays);
        /* Passes nobody needs: absent, and no rays of their kind. */
        if (!strstr(jb->passes, "ao"))
            assert_int_equal(st->rays_ao, 0);
        if (!strstr(jb->passes, "projection") && !strstr(jb->passes, "footprint"))
            assert_int_equal(st->rays_projection, 0);
        static const char *const all[] = {"projection", "footprint", "ao", "normal", "normal-variance", "curvature",
                                          "vertex-color", "material", "low-material", "bent-normal",
                                          "thickness", "height", "object-normal", "position", "id"};
        for (size_t a = 0; a < sizeof all / sizeof all[0]; ++a) {
            int listed = 0;
            for (int i = 0; i < expected; ++i)
                listed |= !strcmp(names[i], all[a]);
            if (!listed && find_stats(st, all[a]))
                fail_msg("%s: pass %s ran although no signal needs it", jb->what, all[a]);
        }
        assert_int_equal(st->covered_texels, (uint64_t)size * size);
        assert_int_equal(st->miss_texels, 0);
        for (int s = 0; s < MB_SIG_COUNT; ++s)
            if ((res.signals[s] != NULL) != ((requested & BIT(s)) != 0))
                fail_msg("%s: signal %s %s", jb->what, mb_signal_name((mb_signal)s),
                         res.signals[s] ? "baked but not requested" : "requested but not baked");
        mb_bake_result_free(&res);

        /* A plan that needs the high poly refuses to bake without one. */
        if (jb->needs_high) {
            assert_int_equal(mb_bake(&low, NULL, &o, &res, &err), MB_ERR_USAGE);
            assert_non_null(strstr(err.message, "high poly"));
        }
    }
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* On a low poly that covers part of the map (the sculpt's six charts with gutters), the plan
 * with the low counts the covered positions: its estimates equal what the bake traced (no
 * projection misses here), the footprint's at most (the bake refines the texels that spread),
 * and the plan without the low is an upper bound of the plan with it. */
static void test_estimates_follow_coverage(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_sculpt(20000, &low, &high, &err), &err);
    static const struct { int k; mb_signal_set signals; } cases[] = {
        {1, 0},
        {3, 0},
        {1, BIT(MB_SIG_NORMAL_VARIANCE) | BIT(MB_SIG_AO)},
        {2, BIT(MB_SIG_FILTERED_SMOOTHNESS)},
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; ++c) {
        mb_bake_options o = options(48);
        o.samples = 5; /* not a multiple of K^2: the remainder rule counts */
        o.supersample = cases[c].k;
        o.signals_given = cases[c].signals != 0;
        o.signals = cases[c].signals;
        mb_bake_plan bound, exact;
        mb_test_check(mb_bake_plan_passes(NULL, &o, &bound, &err), &err);
        mb_test_check(mb_bake_plan_passes(&low, &o, &exact, &err), &err);
        mb_bake_result res;
        mb_test_check(mb_bake(&low, &high, &o, &res, &err), &err);
        assert_int_equal(res.stats.miss_texels, 0);
        assert_true(res.stats.covered_texels < res.stats.texels);
        assert_int_equal(exact.pass_count, res.stats.pass_count);
        uint64_t total = 0;
        for (int i = 0; i < exact.pass_count; ++i) {
            assert_string_equal(exact.passes[i].name, res.stats.passes[i].name);
            /* The default footprint refines the texels that spread, which the plan cannot see
             * without the high poly: it counts every texel's first positions, a lower bound. */
            const int footprint = !strcmp(exact.passes[i].name, "footprint");
            if (footprint ? exact.passes[i].estimated_rays > res.stats.passes[i].rays
                          : exact.passes[i].estimated_rays != res.stats.passes[i].rays)
                fail_msg("K=%d: %s estimated %llu rays, traced %llu", cases[c].k, exact.passes[i].name,
                         (unsigned long long)exact.passes[i].estimated_rays,
                         (unsigned long long)res.stats.passes[i].rays);
            assert_true(bound.passes[i].estimated_rays >= exact.passes[i].estimated_rays);
            total += exact.passes[i].estimated_rays;
        }
        assert_int_equal(exact.estimated_rays, total);
        assert_true(bound.estimated_rays > exact.estimated_rays);
        mb_bake_result_free(&res);
    }
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

static void test_signal_names_and_neutrals(void **state)
{
    (void)state;
    for (int s = 0; s < MB_SIG_COUNT; ++s) {
        const char *name = mb_signal_name((mb_signal)s);
        assert_string_not_equal(name, "unknown");
        assert_int_equal(mb_signal_from_name(name), s);
    }
    assert_string_equal(mb_signal_name(MB_SIG_COUNT), "unknown");
    assert_int_equal(mb_signal_from_name("normal-varience"), MB_SIG_COUNT);
    assert_int_equal(mb_signal_from_name(NULL), MB_SIG_COUNT);
    assert_string_equal(mb_signal_name(MB_SIG_NORMAL_VARIANCE), "normal-variance");
    assert_string_equal(mb_signal_name(MB_SIG_VERTEX_COLOR_A), "vertex-color.a");
    assert_string_equal(mb_signal_name(MB_SIG_LOW_MATERIAL_ROUGHNESS), "low-material.roughness");
    assert_true(mb_signal_neutral(MB_SIG_AO) == 1.0f);
    assert_true(mb_signal_neutral(MB_SIG_NORMAL_X) == 0.5f);
    assert_true(mb_signal_neutral(MB_SIG_NORMAL_Y) == 0.5f);
    assert_true(mb_signal_neutral(MB_SIG_NORMAL_Z) == 1.0f);
    assert_true(mb_signal_neutral(MB_SIG_CURVATURE) == 0.5f);
    assert_true(mb_signal_neutral(MB_SIG_CAVITY) == 0.0f);
    assert_true(mb_signal_neutral(MB_SIG_MATERIAL_METALLIC) == 0.0f);
}

/* Texels nothing covers hold each signal's neutral value (padding off); filtered-smoothness's is
 * the resolved base. */
static void test_uncovered_texels_are_neutral(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0};
    everything_fixture(&low, &high);
    /* Squeeze the low poly's UVs into the left half of the map. */
    for (size_t i = 0; i < 6 * low.triangle_count; i += 2)
        low.uvs[i] *= 0.5f;
    mb_bake_options o = options(16);
    o.signals_given = 1;
    o.signals = MB_SIGNAL_ALL;
    o.has_base_smoothness = 1;
    o.base_smoothness = 0.3f;
    mb_bake_result res;
    mb_error err = {{0}};
    mb_test_check(mb_bake(&low, &high, &o, &res, &err), &err);
    for (int s = 0; s < MB_SIG_COUNT; ++s) {
        float want = s == MB_SIG_FILTERED_SMOOTHNESS ? 0.3f : mb_signal_neutral((mb_signal)s);
        for (int y = 0; y < 16; ++y)
            for (int x = 8; x < 16; ++x)
                if (res.signals[s][y * 16 + x] != want)
                    fail_msg("%s at (%d, %d): %g, not the neutral %g", mb_signal_name((mb_signal)s), x, y,
                             (double)res.signals[s][y * 16 + x], (double)want);
    }
    mb_bake_result_free(&res);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* One way to count: the footprint's projection rays are counted once, under the footprint's
 * entry of the passes table, and rays.projection is the projection's plus the footprint's; the
 * pass that reads the footprint (normal-variance) and the normal trace none of their own, the plan
 * estimates the footprint's exactly, and the totals add up. */
static void test_footprint_rays_counted_once(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0};
    everything_fixture(&low, &high);
    const uint64_t texels = 16 * 16, n = MB_FOOTPRINT_SAMPLES_DEFAULT;
    mb_bake_options o = options(16);
    o.signals_given = 1;
    o.signals = BIT(MB_SIG_AO) | BIT(MB_SIG_NORMAL_VARIANCE) | BIT(MB_SIG_NORMAL_X);
    o.supersample = 2;
    mb_error err = {{0}};
    mb_bake_plan plan;
    mb_bake_result res;
    mb_test_check(mb_bake_plan_passes(&low, &o, &plan, &err), &err);
    mb_test_check(mb_bake(&low, &high, &o, &res, &err), &err);
    const mb_bake_stats *st = &res.stats;
    const mb_pass_stats *projection = find_stats(st, "projection"), *footprint = find_stats(st, "footprint"),
                        *ao = find_stats(st, "ao"), *nv = find_stats(st, "normal-variance"),
                        *normal = find_stats(st, "normal");
    assert_non_null(projection), assert_non_null(footprint), assert_non_null(ao), assert_non_null(nv);
    assert_non_null(normal);
    assert_int_equal(projection->rays, texels * 4);
    assert_int_equal(footprint->rays, texels * n);
    assert_int_equal(nv->rays, 0);
    assert_int_equal(normal->rays, 0);
    assert_int_equal(st->rays_projection, projection->rays + footprint->rays);
    assert_int_equal(st->rays_ao, ao->rays);
    uint64_t sum = 0;
    for (int i = 0; i < st->pass_count; ++i)
        sum += st->passes[i].rays;
    assert_int_equal(sum, st->rays_projection + st->rays_ao);
    assert_int_equal(st->projection_samples, texels * 4 + texels * n);
    assert_int_equal(st->footprint_samples, (int)n);
    for (int i = 0; i < plan.pass_count; ++i) {
        const mb_plan_pass *pp = &plan.passes[i];
        if (!strcmp(pp->name, "footprint")) {
            assert_int_equal(pp->estimated_rays, footprint->rays);
            assert_true(pp->traces_rays);
            assert_int_equal(pp->needed_by, BIT(MB_SIG_NORMAL_VARIANCE)); /* the normal reads the projection */
        } else if (!strcmp(pp->name, "normal-variance") || !strcmp(pp->name, "normal")) {
            assert_int_equal(pp->estimated_rays, 0);
            assert_false(pp->traces_rays);
        }
    }
    assert_int_equal(plan.estimated_rays, sum);
    mb_bake_result_free(&res);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}


/* Which bakes read the high poly's textures comes from the planned passes: the material pass
 * and the passes its normal map perturbs do; AO, thickness, vertex colours, position and the low
 * poly's own materials do not; nor do options that ask for nothing or are invalid. */
static void test_texture_readers_from_the_table(void **state)
{
    (void)state;
    static const struct {
        mb_signal signal;
        int reads;
    } cases[] = {
        {MB_SIG_AO, 0},
        {MB_SIG_THICKNESS, 0},
        {MB_SIG_VERTEX_COLOR_R, 0},
        {MB_SIG_POSITION_X, 0},
        {MB_SIG_BENT_NORMAL_X, 0},
        {MB_SIG_MATERIAL_METALLIC, 1},
        {MB_SIG_MATERIAL_OCCLUSION, 1},
        {MB_SIG_MATERIAL_BASE_COLOR_DESATURATED, 1},
        {MB_SIG_NORMAL_X, 1},
        {MB_SIG_OBJECT_NORMAL_Z, 1},
        {MB_SIG_FILTERED_SMOOTHNESS, 1},
    };
    mb_bake_options o;
    memset(&o, 0, sizeof o);
    assert_int_equal(mb_bake_reads_high_textures(&o), 0); /* nothing asked: AO */
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        memset(&o, 0, sizeof o);
        o.signals_given = 1;
        o.signals = MB_SIGNAL_BIT(cases[i].signal);
        if (mb_bake_reads_high_textures(&o) != cases[i].reads)
            fail_msg("%s: reads textures %d, expected %d", mb_signal_name(cases[i].signal), !cases[i].reads,
                     cases[i].reads);
    }
    memset(&o, 0, sizeof o);
    o.signals_given = 1;
    o.signals = MB_SIGNAL_BIT(MB_SIG_NORMAL_X);
    o.width = -4; /* invalid: the bake refuses it itself */
    assert_int_equal(mb_bake_reads_high_textures(&o), 0);
}
static void test_option_errors(void **state)
{
    (void)state;
    mb_mesh low = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_plane(2, &low, NULL, &err), &err);
    mb_bake_plan plan;
    mb_bake_result res;
    mb_bake_options o = options(8);
    o.signals_given = 1;
    o.signals = (mb_signal_set)1 << 40;
    assert_int_equal(mb_bake_plan_passes(NULL, &o, &plan, &err), MB_ERR_USAGE);
    assert_int_equal(mb_bake(&low, NULL, &o, &res, &err), MB_ERR_USAGE);
    o = options(8);
    o.has_base_smoothness = 1;
    o.base_smoothness = 1.5f;
    assert_int_equal(mb_bake_plan_passes(NULL, &o, &plan, &err), MB_ERR_USAGE);
    o = options(8);
    o.footprint_samples = MB_FOOTPRINT_SAMPLES_MAX + 1;
    assert_int_equal(mb_bake_plan_passes(NULL, &o, &plan, &err), MB_ERR_USAGE);
    assert_non_null(strstr(err.message, "footprint"));
    o = options(8);
    o.normal_convention = (mb_normal_convention)7;
    assert_int_equal(mb_bake_plan_passes(&low, &o, &plan, &err), MB_ERR_USAGE);
    o = options(0);
    o.width = -3;
    assert_int_equal(mb_bake_plan_passes(NULL, &o, &plan, &err), MB_ERR_USAGE);
    assert_true(strlen(err.message) > 0);
    /* A signal whose input the mesh lacks is an input error naming it. */
    mb_mesh high = {0};
    mb_test_check(mb_fixture_plane(2, NULL, &high, &err), &err);
    static const struct { mb_signal_set signals; const char *needle; } lacking[] = {
        {BIT(MB_SIG_VERTEX_COLOR_G), "colour"},
        {BIT(MB_SIG_MATERIAL_ROUGHNESS), "material"},
        {BIT(MB_SIG_LOW_MATERIAL_METALLIC), "low poly"},
    };
    for (size_t i = 0; i < sizeof lacking / sizeof lacking[0]; ++i) {
        o = options(8);
        o.signals_given = 1;
        o.signals = lacking[i].signals;
        assert_int_equal(mb_bake(&low, &high, &o, &res, &err), MB_ERR_INPUT);
        assert_non_null(strstr(err.message, lacking[i].needle));
    }
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_signal_names_and_neutrals),
        cmocka_unit_test(test_plans_and_counters),
        cmocka_unit_test(test_estimates_follow_coverage),
        cmocka_unit_test(test_footprint_rays_counted_once),
        cmocka_unit_test(test_uncovered_texels_are_neutral),
        cmocka_unit_test(test_option_errors),
        cmocka_unit_test(test_texture_readers_from_the_table),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
