/* fuzz_pack_source.c - mb_pack_source_parse (the source text of `maskbake pack --r ...`) on
 * the input up to its first NUL. Checks the rules of pack.h: success or MB_ERR_USAGE with a
 * one-line message; a constant lies in [0, 1]; otherwise the text is the path followed by
 * exactly the ":r|g|b|a" and ":invert" modifiers that were parsed, each at most once. */
#define _POSIX_C_SOURCE 200809L
#include "fuzz/fuzz_util.h"
#include "pack/pack.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Consumes the modifier suffixes of rest (text after the path); returns 1 when they are
 * exactly the channel and invert flags the parser reported. */
static int modifiers_match(const char *rest, int channel, int invert)
{
    static const char *const words[] = {"r", "g", "b", "a", "invert"};
    int seen_channel = -1, seen_invert = 0;
    while (*rest) {
        if (*rest != ':')
            return 0;
        ++rest;
        size_t len = strcspn(rest, ":");
        int m = -1;
        for (int i = 0; i < 5; ++i)
            if (strlen(words[i]) == len && !strncmp(rest, words[i], len))
                m = i;
        if (m < 0 || (m == 4 && seen_invert) || (m < 4 && seen_channel >= 0))
            return 0;
        if (m == 4)
            seen_invert = 1;
        else
            seen_channel = m;
        rest += len;
    }
    return seen_channel == channel && seen_invert == invert;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = malloc(size + 1);
    if (!text)
        return 0;
    memcpy(text, data, size);
    text[size] = 0;

    mb_pack_source *src = malloc(sizeof *src);  /* 4 KiB of path: keep it off the stack */
    if (!src) {
        free(text);
        return 0;
    }
    mb_error err = {{0}};
    mb_result r = mb_pack_source_parse(text, src, &err);
    if (r != MB_OK) {
        MB_FUZZ_REQUIRE(r == MB_ERR_USAGE, "mb_pack_source_parse failed with a code other than usage");
        mb_fuzz_check_error(&err, NULL);
        MB_FUZZ_REQUIRE(!src->is_set, "a rejected source is marked as set");
    } else if (src->is_constant) {
        MB_FUZZ_REQUIRE(src->is_set, "a parsed constant is not marked as set");
        MB_FUZZ_REQUIRE(src->constant >= 0.0f && src->constant <= 1.0f, "a constant outside [0, 1]");
        MB_FUZZ_REQUIRE(src->constant == (float)strtod(text, NULL), "a constant that is not the text's value");
    } else {
        size_t len = strnlen(src->path, sizeof src->path);
        MB_FUZZ_REQUIRE(src->is_set, "a parsed path is not marked as set");
        MB_FUZZ_REQUIRE(len > 0 && len < sizeof src->path, "an empty or unterminated path");
        MB_FUZZ_REQUIRE(src->channel >= -1 && src->channel <= 3, "a channel outside -1..3");
        MB_FUZZ_REQUIRE(src->invert == 0 || src->invert == 1, "invert is not a flag");
        MB_FUZZ_REQUIRE(!strncmp(text, src->path, len), "the path is not the start of the text");
        MB_FUZZ_REQUIRE(modifiers_match(text + len, src->channel, src->invert),
                        "the text after the path is not the parsed modifiers");
    }
    free(src);
    free(text);
    return 0;
}
