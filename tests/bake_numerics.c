/* bake_numerics.c - hard cases stay numerically stable: scale-free offsets, back faces, cage
 * checks, hostile fixtures and UVs outside [0, 1]. Each test states what a correct bake gives.
 *
 * Statistical checks follow tests/ao_expect.h (several sigma at any seed: run with
 * MB_TEST_SEED=N to try another). Every hostile bake goes through bake_hostile, which also
 * demands finite values everywhere and the same bits for 1 and 2 threads.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "bake/raster.h"
#include "fixtures/fixtures.h"
#include "maskbake.h"
#include "tests/ao_expect.h"
#include "tests/test_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ------------------------------------------------------------------ helpers */

/* Bakes with 1 and with 2 threads; asserts both succeed, agree bit for bit (planes, masks and
 * counts) and hold finite AO everywhere. Returns the 2-thread result in *res. */
static void bake_hostile(const mb_mesh *low, const mb_mesh *high, const mb_bake_options *o,
                         mb_bake_result *res, const char *what)
{
    mb_bake_result one;
    mb_bake_options o1 = *o, o2 = *o;
    o1.threads = 1;
    o2.threads = 2;
    ao_bake(low, high, &o1, &one);
    ao_bake(low, high, &o2, res);
    const size_t n = (size_t)res->width * (size_t)res->height;
    const float *ao = res->signals[MB_SIG_AO];
    assert_non_null(ao);
    for (size_t i = 0; i < n; ++i)
        if (!isfinite(ao[i]) || ao[i] < 0.0f || ao[i] > 1.0f)
            fail_msg("%s: texel %zu: AO %g is not a finite value in [0, 1]", what, i, (double)ao[i]);
    if (memcmp(ao, one.signals[MB_SIG_AO], n * sizeof *ao) != 0)
        fail_msg("%s: AO differs between 1 and 2 threads", what);
    assert_memory_equal(res->coverage, one.coverage, n);
    assert_memory_equal(res->miss, one.miss, n);
    assert_int_equal(res->stats.covered_texels, one.stats.covered_texels);
    assert_int_equal(res->stats.miss_texels, one.stats.miss_texels);
    assert_int_equal(res->stats.overlap_texels, one.stats.overlap_texels);
    assert_int_equal(res->stats.rays_ao, one.stats.rays_ao);
    assert_int_equal(res->stats.backface_hits, one.stats.backface_hits);
    assert_int_equal(res->stats.uv_clipped_triangles, one.stats.uv_clipped_triangles);
    mb_bake_result_free(&one);
}

/* The exact answer is one constant (ctx: a double). */
static double constant_exact(const void *ctx, double u, double v)
{
    (void)u, (void)v;
    return *(const double *)ctx;
}

static double diagonal_of(const mb_mesh *m)
{
    double lo[3], hi[3];
    return mb_mesh_bounds(m, lo, hi);
}

/* Appends triangles (3 corners of xyz each, facing +y whatever their order) to a mesh with
 * normals; the new vertices get normal (0, 1, 0). */
static void append_up_triangles(mb_mesh *m, const double (*corners)[3][3], size_t count)
{
    mb_error err = {{0}};
    mb_mesh out = {0};
    mb_test_check(mb_mesh_alloc(&out, m->vertex_count + 3 * count, m->triangle_count + count, 1, 0, 0, &err),
                &err);
    memcpy(out.positions, m->positions, 3 * m->vertex_count * sizeof(double));
    memcpy(out.normals, m->normals, 3 * m->vertex_count * sizeof(float));
    memcpy(out.indices, m->indices, 3 * m->triangle_count * sizeof(uint32_t));
    for (size_t t = 0; t < count; ++t) {
        const double *a = corners[t][0], *b = corners[t][1], *c = corners[t][2];
        double cy = (b[2] - a[2]) * (c[0] - a[0]) - (b[0] - a[0]) * (c[2] - a[2]);
        const double *order[3] = {a, cy < 0 ? c : b, cy < 0 ? b : c};
        for (int k = 0; k < 3; ++k) {
            size_t v = m->vertex_count + 3 * t + (size_t)k;
            memcpy(out.positions + 3 * v, order[k], 3 * sizeof(double));
            out.normals[3 * v] = 0, out.normals[3 * v + 1] = 1, out.normals[3 * v + 2] = 0;
            out.indices[3 * (m->triangle_count + t) + (size_t)k] = (uint32_t)v;
        }
    }
    mb_mesh_free(m);
    *m = out;
}

/* ------------------------------------------------------------------ 1. scale-free offsets */

/* Row-major rotation about y by a, then about x by b. */
static void rotation(double a, double b, double rot[9])
{
    const double ry[9] = {cos(a), 0, sin(a), 0, 1, 0, -sin(a), 0, cos(a)};
    const double rx[9] = {1, 0, 0, 0, cos(b), -sin(b), 0, sin(b), cos(b)};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            rot[3 * i + j] = ry[3 * i] * rx[j] + ry[3 * i + 1] * rx[3 + j] + ry[3 * i + 2] * rx[6 + j];
}

/* The same well (r = h = 1) at 1e-6 .. 1e6 units and 1e5 and 1e7 units from the origin (some
 * rotated) bakes the exact AO: each map's mean error is within 4 sigma of the mean plus 0.001,
 * and each differs from the unit-scale bake by no more than their noise allows. Before the
 * offsets were scale-free, the 1e-4 well baked about 0.05 too bright (mean 0.489 for 0.421). */
static void test_well_is_scale_free(void **state)
{
    (void)state;
    double rot[9];
    rotation(0.7, -1.1, rot);
    const struct { double scale; int rotated; double t[3]; const char *name; } cases[] = {
        {1.0, 0, {0, 0, 0}, "scale 1"},
        {1e-6, 0, {0, 0, 0}, "scale 1e-6"},
        {1e-4, 0, {0, 0, 0}, "scale 1e-4"},
        {1e-3, 1, {0, 0, 0}, "scale 1e-3, rotated"},
        {1e4, 0, {0, 0, 0}, "scale 1e4"},
        {1e6, 1, {0, 0, 0}, "scale 1e6, rotated"},
        {1.0, 0, {1e5, 0, 0}, "1e5 from the origin"},
        {1.0, 1, {-2e5, 1e5, 3e5}, "3.7e5 from the origin, rotated"},
        {1.0, 0, {0, 1e7, 0}, "1e7 from the origin"},
        {1e-4, 0, {10, -3, 7}, "scale 1e-4, 1e5 of its radii from the origin"},
    };
    const ao_well w = {1.0, 1.0, 0.7};
    const int samples = 1024;
    ao_map_error ref = {0, 0, 0, 0};
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; ++k) {
        mb_mesh low = {0}, high = {0};
        mb_error err = {{0}};
        mb_test_check(mb_fixture_well(w.r, w.h, 128, &low, &high, &err), &err);
        const double *r = cases[k].rotated ? rot : NULL;
        mb_mesh_transform(&low, cases[k].scale, r, cases[k].t);
        mb_mesh_transform(&high, cases[k].scale, r, cases[k].t);
        mb_bake_options o = ao_small_options(32, samples);
        mb_bake_result res;
        ao_bake(&low, &high, &o, &res);
        assert_int_equal(res.stats.miss_texels, 0);
        assert_int_equal(res.stats.covered_texels, 32 * 32);
        assert_int_equal(res.stats.backface_hits, 0);
        ao_map_error m = ao_compare_map(&res, samples, ao_well_exact, &w, ao_well_focus, 4, cases[k].name);
        print_message("well, %-45s mean error %+.5f (%+.2f sigma of the mean), worst texel %.2f sigma\n",
                      cases[k].name, m.mean, m.mean / m.mean_sigma, m.worst_z);
        if (k == 0)
            ref = m;
        else if (fabs(m.mean - ref.mean) > 4 * sqrt(m.mean_sigma * m.mean_sigma + ref.mean_sigma * ref.mean_sigma) +
                                               AO_MEAN_ALLOWANCE)
            fail_msg("%s: mean error %+.5f, at scale 1 %+.5f: not the same AO within noise", cases[k].name,
                     m.mean, ref.mean);
        mb_bake_result_free(&res);
        mb_mesh_free(&low);
        mb_mesh_free(&high);
    }
}

/* The scene is traced in a frame scaled by a power of two, so a mesh scaled by 2^k bakes bit
 * for bit like the original (default AO distance and search distances scale with it). */
static void test_power_of_two_scales_bake_identical_bits(void **state)
{
    (void)state;
    const double scales[] = {1.0, 0x1p-40, 0x1p-7, 0x1p20, 0x1p50};
    mb_bake_result ref;
    for (size_t k = 0; k < sizeof scales / sizeof scales[0]; ++k) {
        mb_mesh low = {0}, high = {0};
        mb_error err = {{0}};
        mb_test_check(mb_fixture_well(1.0, 1.5, 64, &low, &high, &err), &err);
        mb_mesh_transform(&low, scales[k], NULL, NULL);
        mb_mesh_transform(&high, scales[k], NULL, NULL);
        mb_bake_options o = ao_small_options(32, 32);
        o.ao_distance = 0; /* the default, 10% of the diagonal: scales too */
        mb_bake_result res;
        ao_bake(&low, &high, &o, &res);
        assert_int_equal(res.stats.miss_texels, 0);
        if (k == 0) {
            ref = res;
        } else {
            if (memcmp(res.signals[MB_SIG_AO], ref.signals[MB_SIG_AO], 32 * 32 * sizeof(float)) != 0)
                fail_msg("scale 2^%d: AO differs from the unit-scale bake", (int)log2(scales[k]));
            assert_memory_equal(res.coverage, ref.coverage, 32 * 32);
            mb_bake_result_free(&res);
        }
        mb_mesh_free(&low);
        mb_mesh_free(&high);
    }
    mb_bake_result_free(&ref);
}

/* ------------------------------------------------------------------ 2. back faces */

/* An inside-out well (reversed winding, negated normals) bakes the right well's AO under the
 * default rule (flip), and every hit counts as back-facing; keep reproduces the silent bug (AO
 * about 1), and so does auto, since the well is open and its shape cannot say which side is out;
 * ignore skips every surface (all miss), and on the right well meets no back face and bakes the
 * exact AO. */
static void test_inside_out_well(void **state)
{
    (void)state;
    const ao_well w = {1.0, 1.0, 0.7};
    const int samples = 1024;
    mb_mesh low = {0}, right = {0}, inverted = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_well(w.r, w.h, 128, &low, &right, &err), &err);
    mb_test_check(mb_fixture_well_inside_out(w.r, w.h, 128, NULL, &inverted, &err), &err);
    mb_bake_options o = ao_small_options(32, samples);
    mb_bake_result ok, flipped, automatic;
    ao_bake(&low, &right, &o, &ok);
    bake_hostile(&low, &inverted, &o, &flipped, "inside-out well, flip");
    o.backface = MB_BACKFACE_AUTO;
    ao_bake(&low, &inverted, &o, &automatic);
    assert_int_equal(automatic.stats.inside_out_triangles, 0);
    o.backface = MB_BACKFACE_FLIP;
    assert_int_equal(ok.stats.backface_hits, 0);
    assert_int_equal(ok.stats.projection_hits, 32 * 32);
    assert_int_equal(flipped.stats.miss_texels, 0);
    assert_int_equal(flipped.stats.projection_hits, 32 * 32);
    assert_int_equal(flipped.stats.backface_hits, 32 * 32);
    ao_map_error a = ao_compare_map(&ok, samples, ao_well_exact, &w, ao_well_focus, 4, "right well");
    ao_map_error b = ao_compare_map(&flipped, samples, ao_well_exact, &w, ao_well_focus, 4, "inside-out well");
    assert_true(fabs(a.mean - b.mean) <= 4 * sqrt(a.mean_sigma * a.mean_sigma + b.mean_sigma * b.mean_sigma));

    o.backface = MB_BACKFACE_KEEP;
    mb_bake_result kept;
    ao_bake(&low, &inverted, &o, &kept);
    assert_int_equal(kept.stats.backface_hits, 32 * 32);
    double sum = 0;
    for (size_t i = 0; i < 32 * 32; ++i)
        sum += kept.signals[MB_SIG_AO][i];
    assert_true(sum / (32 * 32) > 0.95); /* the hemisphere looks into the void under the floor */
    for (size_t i = 0; i < 32 * 32; ++i)
        assert_true(automatic.signals[MB_SIG_AO][i] == kept.signals[MB_SIG_AO][i]);

    o.backface = MB_BACKFACE_IGNORE;
    mb_bake_result skipped, ignored_right;
    ao_bake(&low, &inverted, &o, &skipped);
    assert_int_equal(skipped.stats.miss_texels, 32 * 32);
    assert_int_equal(skipped.stats.backface_hits, 32 * 32);
    ao_bake(&low, &right, &o, &ignored_right);
    assert_int_equal(ignored_right.stats.backface_hits, 0);
    assert_int_equal(ignored_right.stats.miss_texels, 0);
    /* Not bit for bit: with a filter Embree may round a hit's (u, v) differently, which moves
     * the odd grazing ray (seen: one ray of 1024 at one texel). */
    ao_map_error c = ao_compare_map(&ignored_right, samples, ao_well_exact, &w, ao_well_focus, 4,
                                    "right well, ignore");
    assert_true(fabs(a.mean - c.mean) <= 4 * sqrt(a.mean_sigma * a.mean_sigma + c.mean_sigma * c.mean_sigma));

    o.backface = (mb_backface_mode)7;
    mb_bake_result bad;
    assert_int_equal(mb_bake(&low, &right, &o, &bad, &err), MB_ERR_USAGE);
    mb_bake_result_free(&ok);
    mb_bake_result_free(&flipped);
    mb_bake_result_free(&kept);
    mb_bake_result_free(&automatic);
    mb_bake_result_free(&skipped);
    mb_bake_result_free(&ignored_right);
    mb_mesh_free(&low);
    mb_mesh_free(&right);
    mb_mesh_free(&inverted);
}

/* The footprint's projections (normal-variance's input, the default count per texel) follow the
 * back-face rule and count in the back-face figures like the projection's:
 * on the inside-out well every one of them meets a back face; flip bakes the floor's (zero)
 * variance everywhere, ignore skips every surface, so the pass gets no texel. Baked with AO,
 * the counts are the two sets together. */
static void test_normal_variance_footprint_back_faces(void **state)
{
    (void)state;
    const size_t texels = 32 * 32, footprint = MB_FOOTPRINT_SAMPLES_DEFAULT * texels;
    mb_mesh low = {0}, right = {0}, inverted = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_well(1.0, 1.0, 128, &low, &right, &err), &err);
    mb_test_check(mb_fixture_well_inside_out(1.0, 1.0, 128, NULL, &inverted, &err), &err);
    mb_bake_options o = ao_small_options(32, 16);
    o.signals_given = 1;
    o.signals = MB_SIGNAL_BIT(MB_SIG_NORMAL_VARIANCE);
    const mb_backface_mode rules[2] = {MB_BACKFACE_FLIP, MB_BACKFACE_IGNORE};
    for (int k = 0; k < 2; ++k) {
        o.backface = rules[k];
        for (int inside_out = 0; inside_out < 2; ++inside_out) {
            mb_bake_result res;
            ao_bake(&low, inside_out ? &inverted : &right, &o, &res);
            const mb_bake_stats *st = &res.stats;
            assert_int_equal(st->pass_count, 2);
            assert_string_equal(st->passes[0].name, "footprint");
            assert_string_equal(st->passes[1].name, "normal-variance");
            assert_int_equal(st->passes[1].rays, 0);
            assert_int_equal(st->projection_samples, footprint);
            assert_int_equal(st->projection_hits, footprint);
            assert_int_equal(st->backface_hits, inside_out ? footprint : 0);
            const int baked = !(inside_out && rules[k] == MB_BACKFACE_IGNORE);
            assert_int_equal(st->passes[1].texels, baked ? texels : 0);
            for (size_t i = 0; i < texels; ++i)
                if (!(res.signals[MB_SIG_NORMAL_VARIANCE][i] >= 0.0f && res.signals[MB_SIG_NORMAL_VARIANCE][i] < 1e-6f))
                    fail_msg("rule %d, inside out %d: texel %zu: normal variance %g on a flat floor", k, inside_out, i,
                             (double)res.signals[MB_SIG_NORMAL_VARIANCE][i]);
            mb_bake_result_free(&res);
        }
    }
    o.backface = MB_BACKFACE_FLIP;
    o.signals |= MB_SIGNAL_BIT(MB_SIG_AO);
    mb_bake_result both;
    ao_bake(&low, &inverted, &o, &both);
    assert_int_equal(both.stats.projection_samples, texels + footprint);
    assert_int_equal(both.stats.backface_hits, texels + footprint);
    mb_bake_result_free(&both);
    mb_mesh_free(&low);
    mb_mesh_free(&right);
    mb_mesh_free(&inverted);
}

/* ------------------------------------------------------------------ 3. cages */

/* A renumbered cage is the same cage; one whose triangles or corners come in another order is
 * an input error naming the first differing triangle; a cage on the low poly (or under it) is
 * counted as not enclosing. */
static void test_cage_order_and_enclosure(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0}, cage = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_well(1.0, 1.0, 64, &low, &high, &err), &err);
    mb_bake_options o = ao_small_options(16, 16);
    mb_bake_result res;

    /* The same positions renumbered (vertex v becomes v + 1 mod n), triangles unchanged: the
     * projection reads the cage through its own indices, so this re-export is the same cage
     * and bakes the same bits as the plain copy. */
    mb_test_check(mb_mesh_copy(&low, &cage, &err), &err);
    const size_t n = low.vertex_count;
    o.cage = &cage;
    for (size_t v = 0; v < n; ++v) /* pushed out along +y so that it encloses */
        cage.positions[3 * v + 1] += 0.05;
    ao_bake(&low, &high, &o, &res);
    mb_bake_result plain = res;
    mb_mesh renumbered = {0};
    mb_test_check(mb_mesh_copy(&cage, &renumbered, &err), &err);
    for (size_t v = 0; v < n; ++v)
        memcpy(renumbered.positions + 3 * ((v + 1) % n), cage.positions + 3 * v, 3 * sizeof(double));
    for (size_t i = 0; i < 3 * low.triangle_count; ++i)
        renumbered.indices[i] = (uint32_t)((cage.indices[i] + 1) % n);
    o.cage = &renumbered;
    ao_bake(&low, &high, &o, &res);
    assert_memory_equal(res.signals[MB_SIG_AO], plain.signals[MB_SIG_AO], 16 * 16 * sizeof(float));
    mb_bake_result_free(&res);
    mb_bake_result_free(&plain);
    /* Triangles 0 and 1 swapped: the cage's corners no longer match the low poly's. */
    for (int k = 0; k < 3; ++k) {
        uint32_t t = renumbered.indices[k];
        renumbered.indices[k] = renumbered.indices[3 + k];
        renumbered.indices[3 + k] = t;
    }
    assert_int_equal(mb_bake(&low, &high, &o, &res, &err), MB_ERR_INPUT);
    if (!strstr(err.message, "does not connect like the low poly"))
        fail_msg("message does not explain the mismatch: %s", err.message);
    mb_mesh_free(&renumbered);
    o.cage = &cage;
    memcpy(cage.positions, low.positions, 3 * n * sizeof(double));
    /* Only triangle 5 listed in another corner order. */
    memcpy(cage.positions, low.positions, 3 * n * sizeof(double));
    memcpy(cage.indices, low.indices, 3 * low.triangle_count * sizeof(uint32_t));
    uint32_t *q = cage.indices + 15, k = q[0];
    q[0] = q[1], q[1] = q[2], q[2] = k;
    assert_int_equal(mb_bake(&low, &high, &o, &res, &err), MB_ERR_INPUT);
    if (!strstr(err.message, "triangle 5 "))
        fail_msg("message does not name triangle 5: %s", err.message);
    memcpy(cage.indices, low.indices, 3 * low.triangle_count * sizeof(uint32_t));

    /* Identical to the low poly: every vertex has zero offset. */
    ao_bake(&low, &high, &o, &res);
    assert_int_equal(res.stats.cage_vertices_not_enclosing, n);
    mb_bake_result_free(&res);
    /* Pushed out along the normal (+y): encloses; vertices with x < 0 pushed in instead: those
     * are counted, exactly. */
    size_t below = 0;
    for (size_t v = 0; v < n; ++v) {
        int in = low.positions[3 * v] < 0;
        below += (size_t)in;
        cage.positions[3 * v + 1] = low.positions[3 * v + 1] + (in ? -0.1 : 0.1);
    }
    assert_true(below > 0 && below < n);
    ao_bake(&low, &high, &o, &res);
    assert_int_equal(res.stats.cage_vertices_not_enclosing, below);
    mb_bake_result_free(&res);
    o.cage = NULL;
    ao_bake(&low, &high, &o, &res);
    assert_int_equal(res.stats.cage_vertices_not_enclosing, 0);
    mb_bake_result_free(&res);
    mb_mesh_free(&cage);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* ------------------------------------------------------------------ 4. hostile fixtures */

/* A plate 1e-4 of the bounding box thick, its low poly at mid-thickness: facing up it bakes the
 * open sky (exactly 1), facing down the ground under it ((h - t/2)/d)^2; no texel takes the
 * other side's light, although both sides are equally near the low poly. Axis-aligned the two
 * distances tie exactly; rotated and moved, rounding breaks the tie texel by texel (before the
 * front-facing preference, most of the top then baked the plate's inside: AO 0). */
static void test_thin_plate_does_not_leak(void **state)
{
    (void)state;
    mb_mesh probe = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_thin_plate(0.01, 0, NULL, &probe, &err), &err);
    const double t = 1e-4 * diagonal_of(&probe);
    mb_mesh_free(&probe);
    const int samples = 512;
    double rot[9];
    rotation(0.3, 0.4, rot);
    const double shift[3] = {0.1, 0.2, 0.3};
    for (int placed = 0; placed < 2; ++placed)
        for (int down = 0; down < 2; ++down) {
            mb_mesh low = {0}, high = {0};
            mb_test_check(mb_fixture_thin_plate(t, down, &low, &high, &err), &err);
            assert_true(t <= 1.0001e-4 * diagonal_of(&high));
            const double scale = placed ? 1.3 : 1.0;
            if (placed) {
                mb_mesh_transform(&low, scale, rot, shift);
                mb_mesh_transform(&high, scale, rot, shift);
            }
            char what[64];
            snprintf(what, sizeof what, "thin plate, %s%s", down ? "underside" : "top", placed ? ", rotated" : "");
            mb_bake_options o = ao_small_options(32, samples);
            o.ao_distance = scale * MB_FIXTURE_PLATE_AO_DISTANCE;
            mb_bake_result res;
            bake_hostile(&low, &high, &o, &res, what);
            assert_int_equal(res.stats.miss_texels, 0);
            assert_int_equal(res.stats.covered_texels, 32 * 32);
            if (!down) {
                for (size_t i = 0; i < 32 * 32; ++i)
                    if (res.signals[MB_SIG_AO][i] != 1.0f)
                        fail_msg("%s: texel %zu: AO %.6f, expected exactly 1", what, i,
                                 (double)res.signals[MB_SIG_AO][i]);
            } else {
                double g = (MB_FIXTURE_PLATE_HEIGHT - 0.5 * t) / MB_FIXTURE_PLATE_AO_DISTANCE, e = g * g;
                ao_compare_map(&res, samples, constant_exact, &e, NULL, 0, what);
            }
            mb_bake_result_free(&res);
            mb_mesh_free(&low);
            mb_mesh_free(&high);
        }
}

/* T-junctions in the high poly leave no crack (no miss); a real crack 2.5 texels wide misses
 * exactly the 2 columns of texels over it, marks them in the miss map and pads them from their
 * neighbours (the ceiling's AO, 0.39), neither black nor left at the neutral 1. */
static void test_cracks_are_counted_and_padded(void **state)
{
    (void)state;
    const double e = (0.5 / 0.8) * (0.5 / 0.8);
    const int W = 64, samples = 512;
    for (int cracked = 0; cracked < 2; ++cracked) {
        mb_mesh low = {0}, high = {0};
        mb_error err = {{0}};
        mb_test_check(mb_fixture_cracked_floor(cracked ? 2.5 * 2.0 / W : 0.0, &low, &high, &err), &err);
        mb_bake_options o = ao_small_options(W, samples);
        o.ao_distance = 0.8;
        o.padding = 4;
        mb_bake_result res;
        bake_hostile(&low, &high, &o, &res, cracked ? "cracked floor" : "T-junction floor");
        assert_int_equal(res.stats.covered_texels, (uint64_t)W * W);
        if (!cracked) {
            assert_int_equal(res.stats.miss_texels, 0);
            ao_compare_map(&res, samples, constant_exact, &e, NULL, 0, "T-junction floor");
        } else {
            assert_int_equal(res.stats.miss_texels, 2 * W);
            for (int y = 0; y < W; ++y)
                for (int x = 0; x < W; ++x) {
                    size_t i = (size_t)y * W + x;
                    int over_crack = x == W / 2 - 1 || x == W / 2;
                    assert_int_equal(res.miss[i], over_crack);
                    double a = res.signals[MB_SIG_AO][i];
                    if (fabs(a - e) > 5 * ao_sigma(e, samples) + AO_TEXEL_ALLOWANCE)
                        fail_msg("cracked floor: texel (%d, %d)%s: AO %.4f, expected %.4f", x, y,
                                 over_crack ? " (padded)" : "", a, e);
                }
        }
        mb_bake_result_free(&res);
        mb_mesh_free(&low);
        mb_mesh_free(&high);
    }
}

/* Slivers and needles of aspect 1e6, zero-area and duplicated faces in 3D (the high poly is
 * doubled, ceiling included) and in UV, mirrored and overlapping UVs: every covered texel
 * bakes the ceiling's exact AO, nothing misses, overlap is counted. */
static void test_hard_room(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_hard_room(&low, &high, &err), &err);
    const double e = (0.5 / 0.8) * (0.5 / 0.8);
    const int samples = 512;
    mb_bake_options o = ao_small_options(64, samples);
    o.ao_distance = 0.8;
    mb_bake_result res;
    bake_hostile(&low, &high, &o, &res, "hard room");
    assert_int_equal(res.stats.miss_texels, 0);
    assert_true(res.stats.overlap_texels > 0);
    ao_compare_map(&res, samples, constant_exact, &e, NULL, 0, "hard room");
    mb_bake_result_free(&res);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* A high poly 2,500 times larger than the low (the well in a plain of half-size 1e4): the
 * offsets follow the hit triangle, not the scene, so the well still bakes its exact AO. */
static void test_high_far_larger_than_low(void **state)
{
    (void)state;
    const ao_well w = {1.0, 1.0, 0.7};
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_well(w.r, w.h, 128, &low, &high, &err), &err);
    /* The ring between the ground square (half-size 4) and the plain (half-size R), at y = 0. */
    const double S = 4.0, R = 1e4;
    const double sq[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    double ring[8][3][3];
    for (int k = 0; k < 4; ++k) {
        const double *a = sq[k], *b = sq[(k + 1) % 4];
        const double ia[3] = {S * a[0], 0, S * a[1]}, ib[3] = {S * b[0], 0, S * b[1]};
        const double oa[3] = {R * a[0], 0, R * a[1]}, ob[3] = {R * b[0], 0, R * b[1]};
        memcpy(ring[2 * k][0], ia, sizeof ia), memcpy(ring[2 * k][1], oa, sizeof oa);
        memcpy(ring[2 * k][2], ob, sizeof ob);
        memcpy(ring[2 * k + 1][0], ia, sizeof ia), memcpy(ring[2 * k + 1][1], ob, sizeof ob);
        memcpy(ring[2 * k + 1][2], ib, sizeof ib);
    }
    append_up_triangles(&high, (const double (*)[3][3])ring, 8);
    assert_true(diagonal_of(&high) > 2000 * diagonal_of(&low));
    const int samples = 1024;
    mb_bake_options o = ao_small_options(32, samples);
    mb_bake_result res;
    bake_hostile(&low, &high, &o, &res, "well in a plain");
    assert_int_equal(res.stats.miss_texels, 0);
    ao_compare_map(&res, samples, ao_well_exact, &w, ao_well_focus, 4, "well in a plain");
    mb_bake_result_free(&res);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* A high poly 17 times smaller than the low (the well under a low floor 100 times wider):
 * texels beyond the high poly's ground square miss (counted exactly), those over the ground
 * are open (exactly 1), those over the well's floor bake its exact AO. */
static void test_high_far_smaller_than_low(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_well(1.0, 1.0, 128, &low, &high, &err), &err);
    const double widen[9] = {100, 0, 0, 0, 1, 0, 0, 0, 100}; /* x and z only: y stays -1 */
    mb_mesh_transform(&low, 1.0, widen, NULL);
    /* Half-size 70 over 280 texels: texel edges every 0.5 units, so the ground square's edges
     * (|x|, |z| = 4) fall between texel centres and 16 x 16 texels lie over it. */
    const int W = 280, samples = 4096;
    mb_bake_options o = ao_small_options(W, samples);
    mb_bake_result res;
    bake_hostile(&low, &high, &o, &res, "small high poly");
    assert_int_equal(res.stats.covered_texels, (uint64_t)W * W);
    assert_int_equal(res.stats.miss_texels, (uint64_t)W * W - 16 * 16);
    int floor_texels = 0;
    for (int y = 0; y < W; ++y)
        for (int x = 0; x < W; ++x) {
            size_t i = (size_t)y * W + x;
            double px = -70 + 140 * (x + 0.5) / W, pz = -70 + 140 * (y + 0.5) / W, d = hypot(px, pz);
            int over_ground = fabs(px) < 4 && fabs(pz) < 4;
            assert_int_equal(res.miss[i], !over_ground);
            if (!over_ground)
                continue;
            double a = res.signals[MB_SIG_AO][i];
            if (d >= 1.0) {
                if (a != 1.0f)
                    fail_msg("texel (%d, %d) over the open ground: AO %.6f, expected exactly 1", x, y, a);
                continue;
            }
            double e = mb_fixture_well_ao(1.0, 1.0, d);
            ++floor_texels;
            if (fabs(a - e) > 5 * ao_sigma(e, samples) + AO_TEXEL_ALLOWANCE)
                fail_msg("texel (%d, %d) over the well's floor: AO %.4f, exact %.4f", x, y, a, e);
        }
    assert_int_equal(floor_texels, 12);
    mb_bake_result_free(&res);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* Unlimited search distances with the low poly 1000 units above the well (the projection finds
 * the floor through the opening, on the inner side) and 1000 units below it (the floor from
 * beneath, on the outer side): the projection ray starts where its line leaves the high poly's
 * bounds, so it stays finite, and both bake the well's exact AO. */
static void test_unlimited_search_far_low(void **state)
{
    (void)state;
    const ao_well w = {1.0, 1.0, 0.7};
    const struct { double dy; const char *name; } cases[] = {
        {1000.0, "low 1000 above, unlimited search"},
        {-1000.0, "low 1000 below, unlimited search"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; ++k) {
        mb_mesh low = {0}, high = {0};
        mb_error err = {{0}};
        mb_test_check(mb_fixture_well(w.r, w.h, 128, &low, &high, &err), &err);
        const double t[3] = {0, cases[k].dy, 0};
        mb_mesh_transform(&low, 1.0, NULL, t);
        const int samples = 1024;
        mb_bake_options o = ao_small_options(32, samples);
        o.ray_front = o.ray_back = INFINITY;
        mb_bake_result res;
        bake_hostile(&low, &high, &o, &res, cases[k].name);
        assert_int_equal(res.stats.covered_texels, 32 * 32);
        assert_int_equal(res.stats.miss_texels, 0);
        assert_int_equal(res.stats.backface_hits, 0);
        ao_compare_map(&res, samples, ao_well_exact, &w, ao_well_focus, 4, cases[k].name);
        mb_bake_result_free(&res);
        mb_mesh_free(&low);
        mb_mesh_free(&high);
    }
}

/* Two layers under the low plane (y = 0): a plane 0.005 below it, and a lid 0.02 above it that
 * shades the lower plane almost entirely. The nearest rule bakes the lower plane (AO near 0 under
 * the lid); cage-first with ray_front 0.05 starts above the lid and bakes it (open: exactly 1),
 * and with ray_front 0.01 it starts between the two and bakes the lower plane again. */
static void test_projection_rules_two_layers(void **state)
{
    (void)state;
    const struct { mb_projection_rule rule; double front; int lid; const char *name; } cases[] = {
        {MB_PROJECTION_NEAREST, 0.05, 0, "nearest"},
        {MB_PROJECTION_CAGE_FIRST, 0.05, 1, "cage-first, front 0.05"},
        {MB_PROJECTION_CAGE_FIRST, 0.01, 0, "cage-first, front 0.01"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; ++k) {
        mb_mesh low = {0}, high = {0};
        mb_error err = {{0}};
        mb_test_check(mb_fixture_plane(8, &low, &high, &err), &err);
        const double down[3] = {0, -0.005, 0};
        mb_mesh_transform(&high, 1.0, NULL, down);
        const double lid[2][3][3] = {{{-1, 0.02, -1}, {1, 0.02, -1}, {1, 0.02, 1}},
                                     {{-1, 0.02, -1}, {1, 0.02, 1}, {-1, 0.02, 1}}};
        append_up_triangles(&high, lid, 2);
        mb_bake_options o = ao_small_options(32, 256);
        o.projection = cases[k].rule;
        o.ray_front = cases[k].front;
        o.ray_back = 0.05;
        mb_bake_result res;
        bake_hostile(&low, &high, &o, &res, cases[k].name);
        assert_int_equal(res.stats.miss_texels, 0);
        assert_int_equal(res.stats.rays_projection, 32 * 32);
        assert_int_equal(res.stats.projection, cases[k].rule);
        for (int y = 8; y < 24; ++y) /* |x|, |z| < 0.5: the lid covers the AO distance around */
            for (int x = 8; x < 24; ++x) {
                const float a = res.signals[MB_SIG_AO][(size_t)y * 32 + x];
                if (cases[k].lid ? a != 1.0f : !(a < 0.05f))
                    fail_msg("%s: texel (%d, %d): AO %.4f, expected %s", cases[k].name, x, y, (double)a,
                             cases[k].lid ? "exactly 1 (the lid)" : "under 0.05 (the plane under the lid)");
            }
        mb_bake_result_free(&res);
        mb_mesh_free(&low);
        mb_mesh_free(&high);
    }
}

/* A flat-shaded OBJ export of the well (shared vertices, one vn per face, as Blender writes a
 * mesh without smooth shading) loads with flat_shading as its own vertices and face normals,
 * and bakes the AO of the general path (a vertex per face corner, each with the face's normal):
 * the shading normals differ by rounding only, so no texel moves by more than a few rays. */
static void test_flat_shaded_high_bakes_as_split(void **state)
{
    (void)state;
    assert_non_null(mb_test_scratch_dir("bake-numerics-flat"));
    mb_mesh low = {0}, well = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_well(1.0, 1.0, 64, &low, &well, &err), &err);
    const char *path = mb_test_path("flat_well.obj");
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    for (size_t v = 0; v < well.vertex_count; ++v)
        fprintf(f, "v %.17g %.17g %.17g\n", well.positions[3 * v], well.positions[3 * v + 1], well.positions[3 * v + 2]);
    for (size_t t = 0; t < well.triangle_count; ++t) {
        const double *p0 = well.positions + 3 * (size_t)well.indices[3 * t];
        const double *p1 = well.positions + 3 * (size_t)well.indices[3 * t + 1];
        const double *p2 = well.positions + 3 * (size_t)well.indices[3 * t + 2];
        const double a[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
        const double b[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
        const double n[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
        const double l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        fprintf(f, "vn %.4f %.4f %.4f\n", n[0] / l, n[1] / l, n[2] / l); /* 4 decimals, as Blender */
    }
    for (size_t t = 0; t < well.triangle_count; ++t)
        fprintf(f, "f %u//%zu %u//%zu %u//%zu\n", well.indices[3 * t] + 1, t + 1, well.indices[3 * t + 1] + 1, t + 1,
                well.indices[3 * t + 2] + 1, t + 1);
    assert_int_equal(fclose(f), 0);

    mb_mesh split = {0}, flat = {0};
    mb_load_options general = {.flat_shading = 0}, faceted = {.flat_shading = 1};
    mb_test_check(mb_mesh_load(path, &general, &split, &err), &err);
    mb_test_check(mb_mesh_load(path, &faceted, &flat, &err), &err);
    assert_null(split.face_normals);
    assert_non_null(flat.face_normals);
    assert_null(flat.normals);
    assert_int_equal(flat.vertex_count, well.vertex_count);
    assert_true(split.vertex_count > 2 * well.vertex_count);

    const int samples = 256;
    mb_bake_options o = ao_small_options(32, samples);
    mb_bake_result a, b;
    bake_hostile(&low, &split, &o, &a, "split flat well");
    bake_hostile(&low, &flat, &o, &b, "flat-shaded well");
    assert_int_equal(a.stats.miss_texels, 0);
    assert_int_equal(b.stats.miss_texels, 0);
    double worst = 0;
    for (size_t i = 0; i < 32 * 32; ++i)
        worst = fmax(worst, fabs((double)a.signals[MB_SIG_AO][i] - (double)b.signals[MB_SIG_AO][i]));
    if (worst > 4.0 / samples)
        fail_msg("flat-shaded and split high polys differ by %.4f AO at a texel (%.1f rays)", worst, worst * samples);
    ao_compare_map(&b, samples, ao_well_exact, &(ao_well){1.0, 1.0, 0.7}, ao_well_focus, 4, "flat-shaded well");
    mb_bake_result_free(&a);
    mb_bake_result_free(&b);
    mb_mesh_free(&split);
    mb_mesh_free(&flat);
    mb_mesh_free(&low);
    mb_mesh_free(&well);
}

/* ------------------------------------------------------------------ 5. UVs outside [0, 1] */

/* DamagedHelmet's case: every UV in v 1.0005 .. 1.9987. Under the default repeat rule it bakes
 * bit for bit like the same UVs shifted back by one tile; under clip nothing is covered and
 * every triangle is counted as clipped. */
static void test_helmet_uvs_repeat(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0}, shifted = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_helmet_uvs(&low, &high, &err), &err);
    mb_test_check(mb_mesh_copy(&low, &shifted, &err), &err);
    for (size_t i = 1; i < 6 * low.triangle_count; i += 2) {
        assert_true(low.uvs[i] > 1.0f && low.uvs[i] < 2.0f);
        shifted.uvs[i] = low.uvs[i] - 1.0f; /* exact: both in [1, 2) */
    }
    mb_bake_options o = ao_small_options(32, 64);
    mb_bake_result res, ref, clipped;
    bake_hostile(&low, &high, &o, &res, "helmet UVs, repeat");
    ao_bake(&shifted, &high, &o, &ref);
    assert_true(res.stats.covered_texels >= 32 * 32 - 2 * 32);
    assert_int_equal(res.stats.covered_texels, ref.stats.covered_texels);
    assert_int_equal(res.stats.uv_clipped_triangles, 0);
    assert_memory_equal(res.coverage, ref.coverage, 32 * 32);
    assert_memory_equal(res.signals[MB_SIG_AO], ref.signals[MB_SIG_AO], 32 * 32 * sizeof(float));
    o.uv_wrap = MB_UV_WRAP_CLIP;
    ao_bake(&low, &high, &o, &clipped);
    assert_int_equal(clipped.stats.covered_texels, 0);
    assert_int_equal(clipped.stats.uv_clipped_triangles, low.triangle_count);
    mb_bake_result_free(&clipped);
    o.uv_wrap = (mb_uv_wrap)9;
    assert_int_equal(mb_bake(&low, &high, &o, &clipped, &err), MB_ERR_USAGE);
    mb_bake_result_free(&res);
    mb_bake_result_free(&ref);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
    mb_mesh_free(&shifted);
}

/* BoxTextured's case: six charts in six integer tiles (two negative), one mirrored, one lying
 * on another once wrapped. Repeat covers every face's chart (face 5 under face 0: overlap)
 * with exact AO 1 and clips nothing; clip keeps face 0 only and counts the other 10
 * triangles. */
static void test_tiled_box(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_tiled_box(&low, &high, &err), &err);
    const int W = 96;
    mb_bake_options o = ao_small_options(W, 16);
    o.ao_distance = 0;
    for (int clip = 0; clip < 2; ++clip) {
        o.uv_wrap = clip ? MB_UV_WRAP_CLIP : MB_UV_WRAP_REPEAT;
        mb_bake_result res;
        bake_hostile(&low, &high, &o, &res, clip ? "tiled box, clip" : "tiled box, repeat");
        assert_int_equal(res.stats.miss_texels, 0);
        assert_int_equal(res.stats.uv_clipped_triangles, clip ? 10 : 0);
        for (size_t i = 0; i < (size_t)W * W; ++i)
            if (res.coverage[i] && res.signals[MB_SIG_AO][i] != 1.0f)
                fail_msg("texel %zu: AO %.6f on a convex box, expected exactly 1", i,
                         (double)res.signals[MB_SIG_AO][i]);
        /* Which face each chart's centre texel shows. */
        for (int f = 0; f < 6; ++f) {
            double c[2] = {0, 0}, tile[2];
            for (int k = 0; k < 6; ++k)
                c[k % 2] += low.uvs[12 * f + k] / 3.0;
            mb_raster_uv_tile(low.uvs + 12 * f, tile);
            int tf[2];
            mb_fixture_tiled_box_tile(f, tf);
            assert_true(tile[0] == tf[0] && tile[1] == tf[1]);
            int x = (int)floor((c[0] - tile[0]) * W), y = (int)floor((c[1] - tile[1]) * W);
            int visible = !clip || f == 0 || f == 5; /* face 5's cell is face 0's */
            if (res.coverage[(size_t)y * W + x] != visible)
                fail_msg("%s: face %d (tile %d %d): centre texel (%d, %d) covered %d, expected %d",
                         clip ? "clip" : "repeat", f, tf[0], tf[1], x, y, res.coverage[(size_t)y * W + x], visible);
        }
        if (!clip)
            assert_true(res.stats.overlap_texels > 100); /* face 5 on face 0 */
        else
            assert_int_equal(res.stats.overlap_texels, 0);
        mb_bake_result_free(&res);
    }
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* The rule at the raster level: a triangle belongs to its centroid's tile and is shifted as a
 * whole (so a chart across a tile edge is not torn where its triangles' centroids agree); one
 * that still leaves [0, 1] is clipped and counted. */
static void test_uv_tile_rule(void **state)
{
    (void)state;
    mb_error err = {{0}};
    mb_mesh m = {0};
    /* 0: in tile (2, -1), whole; 1: centroid in tile (0, 1) but reaching v = 0.95 (below 1):
     * clipped at the tile's edge; 2: straddles u = 1 with its centroid at u 0.97: clipped. */
    const float uv[18] = {2.1f, -0.9f, 2.4f, -0.9f, 2.1f, -0.6f,
                          0.5f, 0.95f, 0.8f, 1.5f, 0.2f, 1.5f,
                          0.9f, 0.2f, 1.1f, 0.2f, 0.91f, 0.4f};
    mb_test_check(mb_mesh_alloc(&m, 9, 3, 0, 0, 1, &err), &err);
    for (int i = 0; i < 9; ++i) {
        m.indices[i] = (uint32_t)i;
        m.positions[3 * i] = uv[2 * i], m.positions[3 * i + 2] = uv[2 * i + 1];
    }
    memcpy(m.uvs, uv, sizeof uv);
    double tile[2];
    mb_raster_uv_tile(uv, tile);
    assert_true(tile[0] == 2 && tile[1] == -1);
    mb_raster_uv_tile(uv + 6, tile);
    assert_true(tile[0] == 0 && tile[1] == 1);
    mb_raster_bins bins;
    mb_test_check(mb_raster_bins_build_wrap(&m, 64, 64, 16, MB_UV_WRAP_REPEAT, &bins, &err), &err);
    assert_int_equal(bins.clipped_triangles, 2);
    /* Triangle 0 lands at u 0.1 .. 0.4, v 0.1 .. 0.4: its texels are covered by it. */
    mb_texel_sample samples[16 * 16];
    mb_raster_tile_stats st;
    int tile_index = (int)(0.15 * 64 / 16) * bins.tiles_x + (int)(0.15 * 64 / 16);
    mb_raster_tile(&m, &bins, tile_index, 1, samples, &st);
    int x0, y0, w, h;
    mb_raster_tile_rect(&bins, tile_index, &x0, &y0, &w, &h);
    int px = (int)(0.15 * 64) - x0, py = (int)(0.15 * 64) - y0;
    assert_int_equal(samples[py * w + px].triangle, 0);
    mb_raster_bins_free(&bins);
    mb_test_check(mb_raster_bins_build_wrap(&m, 64, 64, 16, MB_UV_WRAP_CLIP, &bins, &err), &err);
    assert_int_equal(bins.clipped_triangles, 3);
    mb_raster_bins_free(&bins);
    assert_int_equal(mb_raster_bins_build_wrap(&m, 64, 64, 16, (mb_uv_wrap)5, &bins, &err), MB_ERR_USAGE);
    mb_mesh_free(&m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_well_is_scale_free),
        cmocka_unit_test(test_power_of_two_scales_bake_identical_bits),
        cmocka_unit_test(test_inside_out_well),
        cmocka_unit_test(test_normal_variance_footprint_back_faces),
        cmocka_unit_test(test_cage_order_and_enclosure),
        cmocka_unit_test(test_thin_plate_does_not_leak),
        cmocka_unit_test(test_cracks_are_counted_and_padded),
        cmocka_unit_test(test_hard_room),
        cmocka_unit_test(test_high_far_larger_than_low),
        cmocka_unit_test(test_high_far_smaller_than_low),
        cmocka_unit_test(test_unlimited_search_far_low),
        cmocka_unit_test(test_projection_rules_two_layers),
        cmocka_unit_test(test_flat_shaded_high_bakes_as_split),
        cmocka_unit_test(test_helmet_uvs_repeat),
        cmocka_unit_test(test_tiled_box),
        cmocka_unit_test(test_uv_tile_rule),
    };
    return cmocka_run_group_tests(tests, NULL, mb_test_scratch_teardown);
}
