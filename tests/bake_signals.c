/* bake_signals.c - the HDRP Lit set's signals against exact answers: bent normal (open plane,
 * a wall's foot, a well), height (steps of known heights, both projection directions, a given
 * range), thickness (a slab and a sphere), object-space normal and position (a plane), ID colours
 * (materials, stability), the rays they cost, and bit-identical planes for any thread count and
 * tile size. Statistical checks use the spread of independent texels (each texel's rays are its
 * own scrambled point set) and keep 6 sigma of margin. */
#define _DEFAULT_SOURCE
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>

#include <cmocka.h>

#include "fixtures/fixtures.h"
#include "maskbake.h"
#include "tests/test_util.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define BIT MB_SIGNAL_BIT

static const mb_signal_set bent_bits =
    BIT(MB_SIG_BENT_NORMAL_X) | BIT(MB_SIG_BENT_NORMAL_Y) | BIT(MB_SIG_BENT_NORMAL_Z);

static mb_bake_options options(int size, int samples, mb_signal_set signals)
{
    mb_bake_options o = mb_test_bake_options(size, samples);
    o.signals_given = 1;
    o.signals = signals;
    return o;
}

/* The decoded vector of texel i of three planes (v * 2 - 1). */
static void decoded(const mb_bake_result *r, mb_signal first, size_t i, double v[3])
{
    for (int c = 0; c < 3; ++c)
        v[c] = 2.0 * r->signals[first + c][i] - 1.0;
}

/* Mean and standard error of n values. */
static void mean_error(const double *v, size_t n, double *mean, double *error)
{
    double s = 0, q = 0;
    for (size_t i = 0; i < n; ++i)
        s += v[i];
    *mean = s / (double)n;
    for (size_t i = 0; i < n; ++i)
        q += (v[i] - *mean) * (v[i] - *mean);
    *error = sqrt(q / (double)(n - 1) / (double)n);
}

/* ---------------------------------------------------------------- bent normal */

/* On the open plane the bent normal is the normal: tangent space (0, 0, 1) up to noise, in
 * agreement with the normal map's own (0, 0, 1). */
static void test_bent_normal_open_plane(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_plane(4, &low, &high, &err), &err);
    mb_bake_options o = options(16, 256, bent_bits | BIT(MB_SIG_NORMAL_X) | BIT(MB_SIG_NORMAL_Y) | BIT(MB_SIG_NORMAL_Z));
    mb_bake_result r;
    mb_test_check(mb_bake(&low, &high, &o, &r, &err), &err);
    const size_t n = 16 * 16;
    double *x = malloc(n * sizeof *x), *y = malloc(n * sizeof *y);
    for (size_t i = 0; i < n; ++i) {
        double b[3], m[3];
        decoded(&r, MB_SIG_BENT_NORMAL_X, i, b);
        decoded(&r, MB_SIG_NORMAL_X, i, m);
        assert_true(fabs(m[0]) < 1e-6 && fabs(m[1]) < 1e-6 && fabs(m[2] - 1) < 1e-6);
        x[i] = b[0], y[i] = b[1];
        /* One texel's 256 cosine rays: tangential sd 0.5 / (2/3) / 16 = 0.047 for independent
         * rays (the scrambled set is no worse); 6 sigma. */
        assert_true(sqrt(b[0] * b[0] + b[1] * b[1]) < 0.28);
    }
    double mx, ex, my, ey;
    mean_error(x, n, &mx, &ex);
    mean_error(y, n, &my, &ey);
    assert_true(fabs(mx) < 6 * ex + 1e-4);
    assert_true(fabs(my) < 6 * ey + 1e-4);
    free(x);
    free(y);
    mb_bake_result_free(&r);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* The exact bent direction's tilt from the floor's normal at distance a from an infinite wall
 * with AO distance D (D below the wall's height and half-length, so every ray that reaches the
 * wall plane within D meets the wall): a ray leaves towards the wall with d_x = -sin(theta)
 * cos(phi) and is occluded iff sin(theta) cos(phi) > a / D. The bent direction is the integral
 * of d cos(theta) over the open directions; its horizontal part points away from the wall.
 * At a = 0 half the hemisphere is occluded: integral over the open half of cos^2 (z) is pi/3,
 * of sin cos cos(phi) (x) is 2/3, so the tilt is atan(2 / pi) = 32.48 degrees. Midpoint
 * quadrature, 1e-6 accurate. */
static double wall_tilt(double a, double D)
{
    enum { NT = 600, NP = 1200 };
    double x = 0, z = 0;
    for (int i = 0; i < NT; ++i) {
        const double th = (i + 0.5) * (M_PI / 2) / NT, st = sin(th), ct = cos(th);
        for (int j = 0; j < NP; ++j) {
            const double ph = (j + 0.5) * 2 * M_PI / NP, towards = st * cos(ph);
            if (towards > 0 && towards * D > a)
                continue; /* occluded */
            const double w = ct * st; /* cos(theta) dOmega / (dtheta dphi) */
            x += -towards * w;
            z += ct * w;
        }
    }
    return atan2(x, z);
}

static void test_bent_normal_wall_foot(void **state)
{
    (void)state;
    /* The quadrature reproduces the closed form at the foot. */
    assert_true(fabs(wall_tilt(0, 1) - atan(2 / M_PI)) < 1e-5);
    const double H = 1, a0 = 0.004, a1 = 0.204, D = 0.5;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_wall(H, a0, a1, &low, &high, &err), &err);
    enum { W = 10, R = 40 };
    for (int object = 0; object <= 1; ++object) {
        mb_bake_options o = options(W, 256, bent_bits);
        o.width = W, o.height = R;
        o.ao_distance = D;
        o.bent_normal_object = object;
        mb_bake_result r;
        mb_test_check(mb_bake(&low, &high, &o, &r, &err), &err);
        for (int i = 0; i < W; ++i) {
            const double a = a0 + (i + 0.5) / W * (a1 - a0), want = wall_tilt(a, D);
            double tilt[R], across[R];
            for (int j = 0; j < R; ++j) {
                double b[3];
                decoded(&r, MB_SIG_BENT_NORMAL_X, (size_t)j * W + (size_t)i, b);
                /* Object space: the floor's normal is +Y, away from the wall +X. Tangent space:
                 * the floor's tangent (increasing u) is +X, its normal m.z. */
                tilt[j] = object ? atan2(b[0], b[1]) : atan2(b[0], b[2]);
                across[j] = object ? b[2] : b[1];
            }
            double mt, et, ma, ea;
            mean_error(tilt, R, &mt, &et);
            mean_error(across, R, &ma, &ea);
            if (!(fabs(mt - want) < 6 * et + 2e-3))
                fail_msg("%s space, a = %.3f: tilt %.4f rad, expected %.4f (+- %.4f)", object ? "object" : "tangent",
                         a, mt, want, et);
            if (i == 0 || i == W - 1)
                print_message("bent normal, %s space, a = %.3f: tilt %.4f +- %.4f rad, exact %.4f\n",
                              object ? "object" : "tangent", a, mt, et, want);
            assert_true(fabs(ma) < 6 * ea + 1e-3);
            assert_true(mt > 0.3); /* away from the wall, close to 32 degrees near its foot */
        }
        mb_bake_result_free(&r);
    }
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* In the well the bent normal leans towards the axis (the opening), and points up it at the
 * centre. */
static void test_bent_normal_well(void **state)
{
    (void)state;
    const double rw = 1, hw = 1, s = 0.7 * rw;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_well(rw, hw, 64, &low, &high, &err), &err);
    enum { N = 24 };
    mb_bake_options o = options(N, 256, bent_bits);
    o.ao_distance = INFINITY;
    o.bent_normal_object = 1;
    mb_bake_result r;
    mb_test_check(mb_bake(&low, &high, &o, &r, &err), &err);
    int leaning = 0, counted = 0;
    for (int j = 0; j < N; ++j)
        for (int i = 0; i < N; ++i) {
            const double x = ((i + 0.5) / N - 0.5) * 2 * s, z = ((j + 0.5) / N - 0.5) * 2 * s, d = hypot(x, z);
            double b[3];
            decoded(&r, MB_SIG_BENT_NORMAL_X, (size_t)j * N + (size_t)i, b);
            assert_true(b[1] > 0.8); /* up the well */
            if (d > 0.3) {
                counted++;
                leaning += (b[0] * x + b[2] * z) / d < 0; /* towards the axis */
            }
            if (d < 0.06)
                assert_true(hypot(b[0], b[2]) < 0.12);
        }
    assert_true(counted > 100);
    assert_int_equal(leaning, counted);
    mb_bake_result_free(&r);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* The bent normal is made from the AO pass's own rays: with AO baked too no ray is added and
 * the AO plane is bit for bit the same; alone, the ao pass traces for it. */
static void test_bent_normal_costs_no_rays(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_trench(1, 1, 100, &low, &high, &err), &err);
    mb_bake_options o = options(16, 64, BIT(MB_SIG_AO));
    o.supersample = 2;
    mb_bake_result ao, both, bent;
    mb_test_check(mb_bake(&low, &high, &o, &ao, &err), &err);
    o.signals |= bent_bits;
    mb_test_check(mb_bake(&low, &high, &o, &both, &err), &err);
    o.signals = BIT(MB_SIG_BENT_NORMAL_Y);
    mb_test_check(mb_bake(&low, &high, &o, &bent, &err), &err);
    assert_true(ao.stats.rays_ao > 0);
    assert_int_equal(both.stats.rays_ao, ao.stats.rays_ao);
    assert_int_equal(bent.stats.rays_ao, ao.stats.rays_ao);
    assert_int_equal(both.stats.rays_projection, ao.stats.rays_projection);
    assert_memory_equal(both.signals[MB_SIG_AO], ao.signals[MB_SIG_AO], 16 * 16 * sizeof(float));
    assert_memory_equal(both.signals[MB_SIG_BENT_NORMAL_Y], bent.signals[MB_SIG_BENT_NORMAL_Y], 16 * 16 * sizeof(float));
    assert_null(bent.signals[MB_SIG_AO]);
    assert_null(bent.signals[MB_SIG_BENT_NORMAL_X]);
    /* Adaptive AO does not feed it (yet): a usage error, not a wrong map. */
    o.samples = 0;
    o.ao_error = 0.05;
    mb_bake_result bad;
    assert_int_equal(mb_bake(&low, &high, &o, &bad, &err), MB_ERR_USAGE);
    assert_non_null(strstr(err.message, "bent-normal"));
    mb_bake_result_free(&ao);
    mb_bake_result_free(&both);
    mb_bake_result_free(&bent);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* ---------------------------------------------------------------- height */

static void test_height_steps(void **state)
{
    (void)state;
    static const double heights[4] = {0.0625, -0.03, 0.1, -0.08};
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_steps(heights, 4, &low, &high, &err), &err);
    enum { N = 32 };
    for (int flipped = 0; flipped <= 1; ++flipped) {
        if (flipped) /* the low faces -Y: the projection runs the other way, and so does the sign */
            for (size_t t = 0; t < low.triangle_count; ++t) {
                uint32_t *c = low.indices + 3 * t, k = c[1];
                float *uv = low.uvs + 6 * t, u0 = uv[2], u1 = uv[3];
                c[1] = c[2], c[2] = k;
                uv[2] = uv[4], uv[3] = uv[5], uv[4] = u0, uv[5] = u1;
            }
        if (flipped)
            for (size_t v = 0; v < low.vertex_count; ++v)
                low.normals[3 * v + 1] = -low.normals[3 * v + 1];
        const double sign = flipped ? -1 : 1;
        mb_bake_options o = options(N, 8, BIT(MB_SIG_HEIGHT));
        o.supersample = 2;
        mb_bake_result r;
        mb_test_check(mb_bake(&low, &high, &o, &r, &err), &err);
        const double lo = r.stats.height_min, hi = r.stats.height_max;
        assert_true(fabs(lo - sign * (flipped ? 0.1 : -0.08)) < 1e-7);
        assert_true(fabs(hi - sign * (flipped ? -0.08 : 0.1)) < 1e-7);
        for (int i = 0; i < N; ++i) {
            if (i % (N / 4) == 0 || i % (N / 4) == N / 4 - 1)
                continue; /* a texel on a step's edge mixes two heights */
            const double want = sign * heights[i / (N / 4)];
            for (int j = 0; j < N; ++j) {
                const double got = lo + r.signals[MB_SIG_HEIGHT][(size_t)j * N + (size_t)i] * (hi - lo);
                if (!(fabs(got - want) < 4e-8))
                    fail_msg("texel (%d, %d): height %.9f, expected %.9f", i, j, got, want);
            }
        }
        /* A given range: recorded as given, values mapped onto it and clamped. */
        o.height_range_given = 1;
        o.height_min = -0.05, o.height_max = 0.05;
        mb_bake_result g;
        mb_test_check(mb_bake(&low, &high, &o, &g, &err), &err);
        assert_true(g.stats.height_min == -0.05 && g.stats.height_max == 0.05);
        const float inside = g.signals[MB_SIG_HEIGHT][1 + 5 * N]; /* step 0 */
        assert_true(fabs((-0.05 + inside * 0.1) - sign * heights[0]) < 1e-7 || (inside == 1.0f && sign * heights[0] > 0.05) ||
                    (inside == 0.0f && sign * heights[0] < -0.05));
        assert_true(g.signals[MB_SIG_HEIGHT][N / 2 + 1 + 5 * N] == (flipped ? 0.0f : 1.0f)); /* step 2 clamps */
        mb_bake_result_free(&g);
        /* A sharded bake cannot find one range for all its shards. */
        o.height_range_given = 0;
        o.shard_index = 1, o.shard_count = 2;
        assert_int_equal(mb_bake(&low, &high, &o, &g, &err), MB_ERR_USAGE);
        mb_bake_result_free(&r);
    }
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* ---------------------------------------------------------------- thickness */

static void thickness_mean(const mb_mesh *low, const mb_mesh *high, int size, double D, double *mean, double *error)
{
    mb_error err = {{0}};
    mb_bake_options o = options(size, 128, BIT(MB_SIG_THICKNESS));
    o.thickness_distance = D;
    mb_bake_result r;
    mb_test_check(mb_bake(low, high, &o, &r, &err), &err);
    assert_true(r.stats.thickness_distance == D);
    assert_int_equal(r.stats.rays_thickness, (uint64_t)size * size * 128);
    assert_int_equal(r.stats.rays_ao, 0);
    const size_t n = (size_t)size * size;
    double *v = malloc(n * sizeof *v);
    size_t k = 0;
    for (size_t i = 0; i < n; ++i)
        if (r.coverage[i] && !r.miss[i])
            v[k++] = r.signals[MB_SIG_THICKNESS][i] * D;
    assert_true(k > n / 2);
    mean_error(v, k, mean, error);
    free(v);
    mb_bake_result_free(&r);
}

static void test_thickness_slab_and_sphere(void **state)
{
    (void)state;
    mb_error err = {{0}};
    static const double ts[2] = {0.05, 0.2};
    for (int k = 0; k < 2; ++k) {
        mb_mesh low = {0}, high = {0};
        const double t = ts[k], D = 0.5;
        mb_test_check(mb_fixture_slab(t, &low, &high, &err), &err);
        double mean, error;
        thickness_mean(&low, &high, 16, D, &mean, &error);
        const double want = 2 * t - t * t / D; /* fixtures.h: the mean capped chord */
        print_message("thickness, slab t = %g, D = %g: %.5f +- %.5f, exact %.5f\n", t, D, mean, error, want);
        if (!(fabs(mean - want) < 6 * error + 1e-4))
            fail_msg("slab t = %g: mean chord %.5f, expected %.5f (+- %.5f)", t, mean, want, error);
        mb_mesh_free(&low);
        mb_mesh_free(&high);
    }
    /* A sphere of radius 1, D above its diameter: Cauchy's mean chord 4 V / S = 4/3. The high is
     * a cube-sphere of 12 * 72^2 triangles, whose facets cut chords by under 1e-3. */
    mb_mesh low = {0}, high = {0};
    mb_test_check(mb_fixture_spheres(12 * 72 * 72, 0, &low, &high, &err), &err);
    double mean, error;
    thickness_mean(&low, &high, 24, 2.5, &mean, &error);
    print_message("thickness, sphere R = 1, D = 2.5: %.5f +- %.5f, exact %.5f\n", mean, error, 4.0 / 3.0);
    if (!(fabs(mean - 4.0 / 3.0) < 6 * error + 2e-3))
        fail_msg("sphere: mean chord %.5f, expected %.5f (+- %.5f)", mean, 4.0 / 3.0, error);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* ---------------------------------------------------------------- object normal, position, id */

static void test_object_normal_and_position_on_a_plane(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_plane(4, &low, &high, &err), &err);
    enum { N = 16 };
    mb_bake_options o = options(N, 8,
                                BIT(MB_SIG_OBJECT_NORMAL_X) | BIT(MB_SIG_OBJECT_NORMAL_Y) | BIT(MB_SIG_OBJECT_NORMAL_Z) |
                                    BIT(MB_SIG_POSITION_X) | BIT(MB_SIG_POSITION_Y) | BIT(MB_SIG_POSITION_Z));
    mb_bake_result r;
    mb_test_check(mb_bake(&low, &high, &o, &r, &err), &err);
    assert_int_equal(r.stats.rays_ao, 0);
    /* The plane's bounds; its flat Y gets the largest extent (2) around 0. */
    static const double lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1};
    for (int c = 0; c < 3; ++c)
        assert_true(r.stats.position_min[c] == lo[c] && r.stats.position_max[c] == hi[c]);
    for (int j = 0; j < N; ++j)
        for (int i = 0; i < N; ++i) {
            const size_t t = (size_t)j * N + (size_t)i;
            assert_true(r.signals[MB_SIG_OBJECT_NORMAL_X][t] == 0.5f && r.signals[MB_SIG_OBJECT_NORMAL_Y][t] == 1.0f &&
                        r.signals[MB_SIG_OBJECT_NORMAL_Z][t] == 0.5f);
            /* x = 2u - 1, z = 2v - 1 at the texel centre, mapped back by the bounds: u, v. */
            assert_true(fabs(r.signals[MB_SIG_POSITION_X][t] - (i + 0.5) / N) < 1e-6);
            assert_true(fabs(r.signals[MB_SIG_POSITION_Z][t] - (j + 0.5) / N) < 1e-6);
            assert_true(r.signals[MB_SIG_POSITION_Y][t] == 0.5f);
        }
    mb_bake_result_free(&r);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

static void test_id_colours(void **state)
{
    (void)state;
    /* Distinct in 8 bits for the first 4096 indices, and the same every call. */
    enum { COUNT = 4096 };
    uint32_t *keys = malloc(COUNT * sizeof *keys);
    for (uint32_t i = 0; i < COUNT; ++i) {
        float a[3], b[3];
        mb_id_color(i, a);
        mb_id_color(i, b);
        assert_memory_equal(a, b, sizeof a);
        keys[i] = 0;
        for (int c = 0; c < 3; ++c) {
            assert_true(a[c] >= 0 && a[c] <= 1);
            keys[i] = keys[i] << 8 | (uint32_t)lrintf(a[c] * 255);
        }
        for (uint32_t j = 0; j < i; ++j)
            if (keys[j] == keys[i])
                fail_msg("id colours %u and %u are the same in 8 bits", j, i);
    }
    free(keys);
    /* Materials: texels wholly on one side take its material's colour; the count is recorded. */
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_two_materials(&low, &high, &err), &err);
    enum { N = 16 };
    mb_bake_options o = options(N, 8, BIT(MB_SIG_ID_R) | BIT(MB_SIG_ID_G) | BIT(MB_SIG_ID_B));
    o.supersample = 3;
    mb_bake_result r;
    mb_test_check(mb_bake(&low, &high, &o, &r, &err), &err);
    assert_int_equal(r.stats.id_source, MB_ID_MATERIAL);
    assert_int_equal(r.stats.id_count, high.material_count);
    for (int j = 0; j < N; ++j)
        for (int i = 0; i < N; ++i) {
            float want[3];
            mb_id_color(high.triangle_materials[0] == 0 ? (i < N / 2 ? 0u : 1u) : (i < N / 2 ? 1u : 0u), want);
            for (int c = 0; c < 3; ++c)
                assert_true(r.signals[MB_SIG_ID_R + c][(size_t)j * N + (size_t)i] == want[c]);
        }
    mb_bake_result_free(&r);
    /* Parts: the plane is one part; vertex colours without colours is an input error. */
    o.id_source = MB_ID_PART;
    mb_test_check(mb_bake(&low, &high, &o, &r, &err), &err);
    assert_int_equal(r.stats.id_count, 1);
    mb_bake_result_free(&r);
    o.id_source = MB_ID_VERTEX_COLOR;
    assert_int_equal(mb_bake(&low, &high, &o, &r, &err), MB_ERR_INPUT);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

/* ---------------------------------------------------------------- determinism */

static void test_bit_identical_for_any_threads(void **state)
{
    (void)state;
    mb_mesh low = {0}, high = {0};
    mb_error err = {{0}};
    mb_test_check(mb_fixture_well(1, 1, 32, &low, &high, &err), &err);
    const mb_signal_set all = BIT(MB_SIG_AO) | bent_bits | BIT(MB_SIG_THICKNESS) | BIT(MB_SIG_HEIGHT) |
                              BIT(MB_SIG_OBJECT_NORMAL_X) | BIT(MB_SIG_OBJECT_NORMAL_Y) | BIT(MB_SIG_OBJECT_NORMAL_Z) |
                              BIT(MB_SIG_POSITION_X) | BIT(MB_SIG_POSITION_Y) | BIT(MB_SIG_POSITION_Z) |
                              BIT(MB_SIG_ID_R) | BIT(MB_SIG_ID_G) | BIT(MB_SIG_ID_B);
    static const struct { int threads, tile; } runs[] = {{1, 64}, {2, 7}, {3, 5}};
    mb_bake_result r[3];
    for (int k = 0; k < 3; ++k) {
        mb_bake_options o = options(20, 16, all);
        o.supersample = 2;
        o.threads = runs[k].threads;
        o.tile_size = runs[k].tile;
        mb_test_check(mb_bake(&low, &high, &o, &r[k], &err), &err);
    }
    for (int k = 1; k < 3; ++k) {
        for (int s = 0; s < MB_SIG_COUNT; ++s)
            if (all & BIT(s))
                assert_memory_equal(r[k].signals[s], r[0].signals[s], 20 * 20 * sizeof(float));
        assert_true(r[k].stats.height_min == r[0].stats.height_min && r[k].stats.height_max == r[0].stats.height_max);
        assert_int_equal(r[k].stats.rays_thickness, r[0].stats.rays_thickness);
    }
    for (int k = 0; k < 3; ++k)
        mb_bake_result_free(&r[k]);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bent_normal_open_plane),
        cmocka_unit_test(test_bent_normal_wall_foot),
        cmocka_unit_test(test_bent_normal_well),
        cmocka_unit_test(test_bent_normal_costs_no_rays),
        cmocka_unit_test(test_height_steps),
        cmocka_unit_test(test_thickness_slab_and_sphere),
        cmocka_unit_test(test_object_normal_and_position_on_a_plane),
        cmocka_unit_test(test_id_colours),
        cmocka_unit_test(test_bit_identical_for_any_threads),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
