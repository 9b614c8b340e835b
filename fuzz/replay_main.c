/* replay_main.c - runs a fuzz target outside libFuzzer: `replay_<name> FILE|DIR...` feeds each
 * file (each regular file of a DIR, in name order, dot-files and README* skipped) to
 * LLVMFuzzerTestOneInput once. The normal build links it with every target, so ctest replays
 * the seeds and tests/regressions/<name>/ with the compiler and sanitizers of that build.
 * A broken contract aborts (the test fails with the file named just above); otherwise exits 0
 * after "N passed, 0 failed". Exit 2 for a missing or unreadable argument. */
#define _DEFAULT_SOURCE
#include "fuzz/fuzz_util.h"

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static int replay_file(const char *path, size_t *count)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "replay: %s: cannot open\n", path);
        return 0;
    }
    size_t cap = 4096, len = 0;
    uint8_t *data = malloc(cap);
    for (;;) {
        if (!data)
            break;
        len += fread(data + len, 1, cap - len, f);
        if (len < cap)
            break;
        uint8_t *grown = realloc(data, cap * 2);
        if (!grown) {
            free(data);
            data = NULL;
            break;
        }
        data = grown;
        cap *= 2;
    }
    int ok = data && !ferror(f);
    fclose(f);
    if (!ok) {
        fprintf(stderr, "replay: %s: cannot read\n", path);
        free(data);
        return 0;
    }
    fprintf(stderr, "replay: %s (%zu bytes)\n", path, len);
    /* A private copy of exactly len bytes, so ASan sees a read past the input's end. */
    uint8_t *exact = malloc(len ? len : 1);
    if (!exact) {
        free(data);
        return 0;
    }
    memcpy(exact, data, len);
    free(data);
    LLVMFuzzerTestOneInput(exact, len);
    free(exact);
    ++*count;
    return 1;
}

static int skip_entry(const struct dirent *e)
{
    return e->d_name[0] != '.' && strncmp(e->d_name, "README", 6) != 0;
}

int main(int argc, char **argv)
{
    size_t count = 0;
    for (int i = 1; i < argc; ++i) {
        struct stat st;
        if (stat(argv[i], &st) != 0) {
            fprintf(stderr, "replay: %s: no such file or directory\n", argv[i]);
            return 2;
        }
        if (!S_ISDIR(st.st_mode)) {
            if (!replay_file(argv[i], &count))
                return 2;
            continue;
        }
        struct dirent **entries = NULL;
        int n = scandir(argv[i], &entries, skip_entry, alphasort);
        if (n < 0) {
            fprintf(stderr, "replay: %s: cannot list\n", argv[i]);
            return 2;
        }
        int ok = 1;
        for (int k = 0; k < n; ++k) {
            char path[4096];
            snprintf(path, sizeof path, "%s/%s", argv[i], entries[k]->d_name);
            if (ok && stat(path, &st) == 0 && S_ISREG(st.st_mode))
                ok = replay_file(path, &count);
            free(entries[k]);
        }
        free(entries);
        if (!ok)
            return 2;
    }
    printf("replay: %zu inputs, no contract broken\n", count);
    return 0;
}
