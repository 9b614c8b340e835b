/* file_digest.c - file hashes and their record (file_digest.h). */
#define _POSIX_C_SOURCE 200809L
#include "core/file_digest.h"

#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int same_file(const mb_file_digest *f, const struct stat *st)
{
    return f->device == st->st_dev && f->inode == st->st_ino && f->size == st->st_size &&
           f->modified.tv_sec == st->st_mtim.tv_sec && f->modified.tv_nsec == st->st_mtim.tv_nsec;
}

const mb_file_digest *mb_file_digests_find(const mb_file_digests *d, const struct stat *st)
{
    for (size_t i = 0; d && i < d->count; ++i)
        if (same_file(&d->items[i], st))
            return &d->items[i];
    return NULL;
}

void mb_file_digests_add(mb_file_digests *d, const struct stat *st, uint64_t hash, const char *names,
                         size_t names_size)
{
    if (!d)
        return;
    mb_file_digest *f = (mb_file_digest *)mb_file_digests_find(d, st);
    if (!f) {
        if (d->count == d->capacity) {
            size_t capacity = d->capacity ? 2 * d->capacity : 8;
            mb_file_digest *grown = realloc(d->items, capacity * sizeof *grown);
            if (!grown)
                return;
            d->items = grown;
            d->capacity = capacity;
        }
        f = &d->items[d->count++];
        *f = (mb_file_digest){st->st_dev, st->st_ino, st->st_size, st->st_mtim, hash, NULL, 0, 0};
    }
    if (names && !f->has_names && (f->names = malloc(names_size ? names_size : 1))) {
        memcpy(f->names, names, names_size);
        f->names_size = names_size;
        f->has_names = 1;
    }
}

/* qsort's order of two names: byte order, the same on every machine and locale. */
static int by_name(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* The XXH3-64 of a folder's entry names in byte order, each with its NUL. Names starting with '.'
 * are left out, as the part-folder loader passes them over (".", "..", a file manager's
 * .DS_Store): a hidden file appearing is no change to the parts. */
static mb_result hash_folder(const char *path, uint64_t *hash, mb_error *err)
{
    DIR *dir = opendir(path);
    if (!dir)
        return mb_error_set(err, MB_ERR_INPUT, "%s: cannot read: %s", path, strerror(errno));
    char **names = NULL;
    size_t count = 0, capacity = 0;
    int ok = 1;
    for (struct dirent *e; ok && (e = readdir(dir));) {
        if (e->d_name[0] == '.')
            continue;
        if (count == capacity) {
            capacity = capacity ? 2 * capacity : 32;
            char **grown = realloc(names, capacity * sizeof *grown);
            ok = grown != NULL;
            names = ok ? grown : names;
        }
        if (ok && (ok = (names[count] = strdup(e->d_name)) != NULL))
            ++count;
    }
    closedir(dir);
    XXH3_state_t *st = ok ? XXH3_createState() : NULL;
    if (st) {
        qsort(names, count, sizeof *names, by_name);
        XXH3_64bits_reset(st);
        for (size_t i = 0; i < count; ++i)
            XXH3_64bits_update(st, names[i], strlen(names[i]) + 1);
        *hash = XXH3_64bits_digest(st);
        XXH3_freeState(st);
    }
    for (size_t i = 0; i < count; ++i)
        free(names[i]);
    free(names);
    return st ? MB_OK : mb_error_set(err, MB_ERR_NOMEM, "out of memory hashing %s", path);
}

mb_result mb_file_hash(const char *path, mb_file_digests *d, uint64_t *hash, mb_error *err)
{
    struct stat info;
    const int known = stat(path, &info) == 0;
    if (known && S_ISDIR(info.st_mode))
        return hash_folder(path, hash, err);
    if (known && !S_ISREG(info.st_mode))
        return mb_error_set(err, MB_ERR_INPUT, "%s: not a regular file", path);
    const mb_file_digest *recorded = known ? mb_file_digests_find(d, &info) : NULL;
    if (recorded) {
        *hash = recorded->hash;
        return MB_OK;
    }
    FILE *f = fopen(path, "rb");
    if (!f)
        return mb_error_set(err, MB_ERR_INPUT, "%s: cannot read: %s", path, strerror(errno));
    const int opened = fstat(fileno(f), &info) == 0; /* the file read, whatever stat saw */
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
    if (bad)
        return mb_error_set(err, MB_ERR_INPUT, "%s: read error", path);
    if (opened)
        mb_file_digests_add(d, &info, *hash, NULL, 0);
    return MB_OK;
}

void mb_file_digests_free(mb_file_digests *d)
{
    for (size_t i = 0; i < d->count; ++i)
        free(d->items[i].names);
    free(d->items);
    memset(d, 0, sizeof *d);
}
