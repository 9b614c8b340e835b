/* sampler.c - counter-based random points and the cosine-weighted hemisphere mapping. */
#include "bake/sampler.h"

#include <math.h>

#define MB_PI_4 0.785398163397448309616f
#define MB_PI_2 1.57079632679489661923f

static inline uint64_t mix64(uint64_t z)
{
    /* splitmix64 finaliser (Stafford's Mix13): full avalanche on 64 bits. */
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

uint64_t mb_hash4(uint64_t seed, uint64_t texel, uint32_t sample, uint32_t dimension)
{
    /* Each key goes through its own finaliser round, offset by distinct odd constants, so no
     * two keys can cancel (a plain xor of the keys would make (t, s) and (s, t) collide). */
    uint64_t h = mix64(seed + 0x9e3779b97f4a7c15ull);
    h = mix64(h ^ (texel + 0x632be59bd9b4e019ull));
    h = mix64(h ^ (((uint64_t)sample << 32 | dimension) + 0x8cb92ba72f3d8dd7ull));
    return h;
}

static void random_point(const mb_sampler *s, uint64_t texel, uint32_t index, uint32_t count,
                         float out[2])
{
    (void)count;
    uint64_t h = mb_hash4(s->seed, texel, index, 0);
    /* One hash gives both coordinates: 24 bits each from disjoint halves. */
    out[0] = (float)(h >> 40) * (1.0f / 16777216.0f);
    out[1] = (float)((h >> 8) & 0xffffffu) * (1.0f / 16777216.0f);
}

void mb_sampler_init(mb_sampler *s, mb_sampler_kind kind, uint64_t seed)
{
    s->kind = kind;
    s->seed = seed;
    switch (kind) {
    case MB_SAMPLER_RANDOM:
    default:
        s->point = random_point;
        break;
    }
}

void mb_cosine_hemisphere(const float p[2], float out[3])
{
    float a = 2.0f * p[0] - 1.0f, b = 2.0f * p[1] - 1.0f;
    float x = 0, y = 0;
    if (a != 0 || b != 0) {
        float r, phi;
        if (fabsf(a) > fabsf(b)) {
            r = a;
            phi = MB_PI_4 * (b / a);
        } else {
            r = b;
            phi = MB_PI_2 - MB_PI_4 * (a / b);
        }
        x = r * cosf(phi);
        y = r * sinf(phi);
    }
    float z2 = 1.0f - x * x - y * y;
    out[0] = x;
    out[1] = y;
    out[2] = z2 > 0 ? sqrtf(z2) : 0.0f;
}

void mb_orthonormal_basis(const float n[3], float t[3], float b[3])
{
    float sign = copysignf(1.0f, n[2]);
    float a = -1.0f / (sign + n[2]);
    float c = n[0] * n[1] * a;
    t[0] = 1.0f + sign * n[0] * n[0] * a;
    t[1] = sign * c;
    t[2] = -sign * n[0];
    b[0] = c;
    b[1] = sign + n[1] * n[1] * a;
    b[2] = -n[1];
}
