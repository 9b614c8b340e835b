/* file_digest.c - file hashes and their record (file_digest.h). */
#define _POSIX_C_SOURCE 200809L
#include "core/file_digest.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int same_file(const mb_file_digest *f, const struct stat *st)
{
    return f->device == st->st_dev && f->inode == st->st_ino && f->size == st->st_size &&
           f->modified.tv_sec == st->st_mtim.tv_sec && f->modified.tv_nsec == st->st_mtim.tv_nsec;
}

void mb_file_digests_add(mb_file_digests *d, const struct stat *st, uint64_t hash)
{
    if (!d)
        return;
    for (size_t i = 0; i < d->count; ++i)
        if (same_file(&d->items[i], st))
            return;
    if (d->count == d->capacity) {
        size_t capacity = d->capacity ? 2 * d->capacity : 8;
        mb_file_digest *grown = realloc(d->items, capacity * sizeof *grown);
        if (!grown)
            return;
        d->items = grown;
        d->capacity = capacity;
    }
    d->items[d->count++] = (mb_file_digest){st->st_dev, st->st_ino, st->st_size, st->st_mtim, hash};
}

mb_result mb_file_hash(const char *path, const mb_file_digests *d, uint64_t *hash, mb_error *err)
{
    struct stat info;
    const int known = stat(path, &info) == 0;
    if (known && !S_ISREG(info.st_mode))
        return mb_error_set(err, MB_ERR_INPUT, "%s: not a regular file", path);
    for (size_t i = 0; known && d && i < d->count; ++i)
        if (same_file(&d->items[i], &info)) {
            *hash = d->items[i].hash;
            return MB_OK;
        }
    FILE *f = fopen(path, "rb");
    if (!f)
        return mb_error_set(err, MB_ERR_INPUT, "%s: cannot read: %s", path, strerror(errno));
    XXH3_state_t *st = XXH3_createState();
    enum { CHUNK = 1 << 20 };
    unsigned char *buf = malloc(CHUNK);
    if (!st || !buf) {
        fclose(f);
        XXH3_freeState(st);
        free(buf);
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory hashing %s", path);
    }
    XXH3_64bits_reset(st);
    size_t n;
    while ((n = fread(buf, 1, CHUNK, f)) > 0)
        XXH3_64bits_update(st, buf, n);
    int bad = ferror(f);
    fclose(f);
    *hash = XXH3_64bits_digest(st);
    XXH3_freeState(st);
    free(buf);
    return bad ? mb_error_set(err, MB_ERR_INPUT, "%s: read error", path) : MB_OK;
}

void mb_file_digests_free(mb_file_digests *d)
{
    free(d->items);
    memset(d, 0, sizeof *d);
}
