/* gltf_synth.c - see gltf_synth.h. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gltf_synth.h"
#include "test_util.h"

size_t blob_add(blob *b, const void *p, size_t n)
{
    while (b->size % 4)
        b->data[b->size++] = 0;
    size_t at = b->size;
    assert_true(at + n <= sizeof b->data);
    memcpy(b->data + at, p, n);
    b->size += n;
    return at;
}

char *base64(const unsigned char *p, size_t n)
{
    static const char *tab = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    char *out = malloc(4 * ((n + 2) / 3) + 1);
    assert_non_null(out);
    size_t o = 0;
    for (size_t i = 0; i < n; i += 3) {
        uint32_t v = (uint32_t)p[i] << 16 | (i + 1 < n ? (uint32_t)p[i + 1] << 8 : 0) | (i + 2 < n ? p[i + 2] : 0);
        out[o++] = tab[v >> 18 & 63];
        out[o++] = tab[v >> 12 & 63];
        out[o++] = i + 1 < n ? tab[v >> 6 & 63] : '=';
        out[o++] = i + 2 < n ? tab[v & 63] : '=';
    }
    out[o] = 0;
    return out;
}

const char *write_gltf(const char *name, const char *json_fmt, const blob *b)
{
    char *b64 = base64(b->data, b->size);
    size_t cap = strlen(json_fmt) + strlen(b64) + 64;
    char *json = malloc(cap);
    assert_non_null(json);
    snprintf(json, cap, json_fmt, b->size, b64);
    const char *path = mb_test_path(name);
    mb_test_write_file(path, json, strlen(json));
    free(json);
    free(b64);
    return path;
}

static void put32(unsigned char *p, uint32_t v)
{
    for (int i = 0; i < 4; ++i)
        p[i] = (unsigned char)(v >> (8 * i));
}

const char *write_glb(const char *name, const char *json, const blob *b)
{
    const size_t jn = strlen(json), jpad = (jn + 3) & ~(size_t)3;
    const size_t bn = b ? b->size : 0, bpad = (bn + 3) & ~(size_t)3;
    const size_t total = 12 + 8 + jpad + (b ? 8 + bpad : 0);
    unsigned char *glb = calloc(1, total);
    assert_non_null(glb);
    put32(glb, 0x46546C67u);
    put32(glb + 4, 2);
    put32(glb + 8, (uint32_t)total);
    put32(glb + 12, (uint32_t)jpad);
    put32(glb + 16, 0x4E4F534Au);
    memcpy(glb + 20, json, jn);
    memset(glb + 20 + jn, ' ', jpad - jn);
    if (b) {
        put32(glb + 20 + jpad, (uint32_t)bpad);
        put32(glb + 24 + jpad, 0x004E4942u);
        memcpy(glb + 28 + jpad, b->data, bn);
    }
    const char *path = mb_test_path(name);
    mb_test_write_file(path, glb, total);
    free(glb);
    return path;
}
