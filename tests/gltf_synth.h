/* gltf_synth.h - glTF and GLB files written by the tests themselves: a binary blob assembled
 * piece by piece (4-byte aligned), embedded as a base64 data URI, written as an external .bin,
 * or put in a GLB's BIN chunk. Every helper asserts instead of returning an error. */
#ifndef MB_TEST_GLTF_SYNTH_H
#define MB_TEST_GLTF_SYNTH_H

#include <stddef.h>
#include <stdint.h>

typedef struct blob {
    unsigned char data[1 << 16];
    size_t size;
} blob;

/* Appends n bytes at the next 4-aligned offset (zero padding); returns that offset. */
size_t blob_add(blob *b, const void *p, size_t n);

/* Base64 of n bytes, NUL-terminated; the caller frees it. */
char *base64(const unsigned char *p, size_t n);

/* The buffers array as a first-stage format writes it (escaped, for snprintf) and as the
 * format write_gltf fills with the blob's size and base64 data. */
#define DATA_URI_BUFFER "\"buffers\":[{\"byteLength\":%%zu,\"uri\":\"data:application/octet-stream;base64,%%s\"}]"
#define DATA_URI_TAIL "\"buffers\":[{\"byteLength\":%zu,\"uri\":\"data:application/octet-stream;base64,%s\"}]"

/* Writes scratch/name, a .gltf whose JSON is fmt with its "%zu" and "%s" (in that order)
 * replaced by the blob's size and base64 data; returns the path (mb_test_path storage). */
const char *write_gltf(const char *name, const char *json_fmt, const blob *b);

/* Writes scratch/name as a GLB: a JSON chunk holding json (space-padded) and, when b is not
 * NULL, a BIN chunk holding the blob (zero-padded); returns the path. */
const char *write_glb(const char *name, const char *json, const blob *b);

#endif
