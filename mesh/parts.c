/* parts.c - bake groups by name: the low poly's parts matched to the high poly's parts.
 *
 * A part's base name is its name without the longest of its side's suffixes it ends with
 * (ASCII case ignored): "Helmet_low" and "helmet_HI" are both "helmet". Each low part joins the
 * group of its base name (groups numbered in order of the low parts), and each high part the
 * group of its own base name, if a low part made one. An explicit pair LOW=HIGH names whole
 * part names (case ignored) and wins over the suffixes for both parts it names. A mesh without
 * parts is one part named "". */
#define _POSIX_C_SOURCE 200809L
#include "maskbake.h"

#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define DEFAULT_LOW_SUFFIXES "_low,_lo,_lp"
#define DEFAULT_HIGH_SUFFIXES "_high,_hi,_hp"

const char *mb_mesh_part_name(const mb_mesh *m, size_t p)
{
    return m->triangle_parts && m->parts && p < m->part_count ? m->parts[p].name : "";
}

size_t mb_mesh_part_count(const mb_mesh *m)
{
    return m->triangle_parts ? m->part_count : 1;
}

/* Nonzero when a[0..na) and b[0..nb) are the same text, ASCII case ignored. */
static int same_text(const char *a, size_t na, const char *b, size_t nb)
{
    if (na != nb)
        return 0;
    for (size_t i = 0; i < na; ++i)
        if (tolower((unsigned char)a[i]) != tolower((unsigned char)b[i]))
            return 0;
    return 1;
}

/* Length of name's base: name without the longest suffix of the comma-separated list it ends
 * with, case ignored. */
static size_t base_length(const char *name, const char *suffixes)
{
    const size_t n = strlen(name);
    size_t best = 0;
    for (const char *s = suffixes; *s;) {
        const char *e = strchr(s, ',');
        const size_t len = e ? (size_t)(e - s) : strlen(s);
        if (len > best && len <= n && same_text(name + n - len, len, s, len))
            best = len;
        s += len + (e != NULL);
    }
    return n - best;
}

/* The pair (index into the split pairs text) naming part `name` on side (0 low, 1 high), or -1. */
static int pair_of(char *const (*pairs)[2], int pair_count, int side, const char *name)
{
    for (int i = 0; i < pair_count; ++i)
        if (same_text(pairs[i][side], strlen(pairs[i][side]), name, strlen(name)))
            return i;
    return -1;
}

/* Appends ", name" (or "name" first, '(unnamed)' for "") to a list of at most size bytes. */
static void list_add(char *list, size_t size, const char *name)
{
    const size_t used = strlen(list);
    if (used + 4 >= size)
        return;
    snprintf(list + used, size - used, "%s'%s'", used ? ", " : "", name[0] ? name : "(unnamed)");
}

mb_result mb_parts_match(const mb_mesh *low, const mb_mesh *high, const mb_part_match_options *opts,
                         mb_part_groups *out, mb_error *err)
{
    mb_part_match_options defaults = {0};
    if (!opts)
        opts = &defaults;
    if (!out)
        return mb_error_set(err, MB_ERR_USAGE, "parts: no result struct");
    memset(out, 0, sizeof *out);
    if (!low || !high)
        return mb_error_set(err, MB_ERR_USAGE, "parts: a low and a high poly are needed");
    const char *low_suffixes = opts->low_suffixes ? opts->low_suffixes : DEFAULT_LOW_SUFFIXES;
    const char *high_suffixes = opts->high_suffixes ? opts->high_suffixes : DEFAULT_HIGH_SUFFIXES;
    const size_t nl = mb_mesh_part_count(low), nh = mb_mesh_part_count(high);

    /* Explicit pairs, split into a copy: "A=B,C=D". */
    char *pair_text = strdup(opts->pairs ? opts->pairs : "");
    int pair_count = 0;
    for (const char *p = pair_text; p && *p; ++p)
        pair_count += *p == '=';
    char *(*pairs)[2] = calloc((size_t)pair_count + 1, sizeof *pairs);
    out->names = calloc(nl + (size_t)pair_count + 1, sizeof *out->names);
    out->low_part_groups = calloc(nl, sizeof *out->low_part_groups);
    out->high_part_groups = calloc(nh, sizeof *out->high_part_groups);
    out->low_triangle_groups = calloc(low->triangle_count + 1, sizeof *out->low_triangle_groups);
    out->high_triangle_groups = calloc(high->triangle_count + 1, sizeof *out->high_triangle_groups);
    size_t *base_of_group = calloc(nl + (size_t)pair_count + 1, sizeof *base_of_group); /* 0: a pair's group */
    const char **key_of_group = calloc(nl + (size_t)pair_count + 1, sizeof *key_of_group);
    mb_result r = MB_OK;
    if (!pair_text || !pairs || !out->names || !out->low_part_groups || !out->high_part_groups ||
        !out->low_triangle_groups || !out->high_triangle_groups || !base_of_group || !key_of_group) {
        r = mb_error_set(err, MB_ERR_NOMEM, "parts: out of memory");
        goto done;
    }
    int k = 0;
    for (char *item = pair_text; item && *item && r == MB_OK;) {
        char *comma = strchr(item, ',');
        if (comma)
            *comma = 0;
        char *eq = strchr(item, '=');
        if (!eq || eq == item || !eq[1] || strchr(eq + 1, '='))
            r = mb_error_set(err, MB_ERR_USAGE, "group pairs: '%s' is not LOW=HIGH (part names)", item);
        else
            *eq = 0, pairs[k][0] = item, pairs[k][1] = eq + 1, ++k;
        item = comma ? comma + 1 : NULL;
    }
    pair_count = k;
    if (r != MB_OK)
        goto done;
    for (int i = 0; i < pair_count && r == MB_OK; ++i) {
        int found[2] = {0, 0};
        for (size_t p = 0; p < nl; ++p)
            found[0] |= same_text(mb_mesh_part_name(low, p), strlen(mb_mesh_part_name(low, p)), pairs[i][0], strlen(pairs[i][0]));
        for (size_t p = 0; p < nh; ++p)
            found[1] |= same_text(mb_mesh_part_name(high, p), strlen(mb_mesh_part_name(high, p)), pairs[i][1], strlen(pairs[i][1]));
        if (!found[0] || !found[1])
            r = mb_error_set(err, MB_ERR_INPUT, "group pairs: the %s poly has no part '%s'", found[0] ? "high" : "low",
                             found[0] ? pairs[i][1] : pairs[i][0]);
    }
    if (r != MB_OK)
        goto done;

    /* Groups, in order of the low parts. */
    for (size_t p = 0; p < nl; ++p) {
        const char *name = mb_mesh_part_name(low, p);
        const int pair = pair_of(pairs, pair_count, 0, name);
        const char *key = pair >= 0 ? pairs[pair][0] : name;
        const size_t base = pair >= 0 ? 0 : base_length(name, low_suffixes);
        size_t g = 0;
        while (g < out->group_count && !(!base_of_group[g] == (pair >= 0) &&
                                         same_text(key_of_group[g], pair >= 0 ? strlen(key_of_group[g]) : base_of_group[g] - 1,
                                                   key, pair >= 0 ? strlen(key) : base)))
            ++g;
        if (g == out->group_count) {
            key_of_group[g] = key;
            base_of_group[g] = pair >= 0 ? 0 : base + 1;
            snprintf(out->names[g].name, sizeof out->names[g].name, "%.*s", (int)(pair >= 0 ? strlen(key) : base), key);
            ++out->group_count;
        }
        out->low_part_groups[p] = (uint32_t)g;
    }
    for (size_t p = 0; p < nh; ++p) {
        const char *name = mb_mesh_part_name(high, p);
        const int pair = pair_of(pairs, pair_count, 1, name);
        out->high_part_groups[p] = MB_GROUP_NONE;
        if (pair >= 0) {
            for (size_t g = 0; g < out->group_count && out->high_part_groups[p] == MB_GROUP_NONE; ++g)
                if (!base_of_group[g] && same_text(key_of_group[g], strlen(key_of_group[g]), pairs[pair][0],
                                                   strlen(pairs[pair][0])))
                    out->high_part_groups[p] = (uint32_t)g;
            continue;
        }
        const size_t base = base_length(name, high_suffixes);
        for (size_t g = 0; g < out->group_count && out->high_part_groups[p] == MB_GROUP_NONE; ++g)
            if (base_of_group[g] && same_text(key_of_group[g], base_of_group[g] - 1, name, base))
                out->high_part_groups[p] = (uint32_t)g;
        out->unmatched_high += out->high_part_groups[p] == MB_GROUP_NONE;
    }
    /* Every group needs a high part: list the low parts of those without. */
    char missing[640] = "";
    size_t missing_count = 0;
    for (size_t p = 0; p < nl; ++p) {
        int has_high = 0;
        for (size_t q = 0; q < nh && !has_high; ++q)
            has_high = out->high_part_groups[q] == out->low_part_groups[p];
        if (!has_high)
            list_add(missing, sizeof missing, mb_mesh_part_name(low, p)), ++missing_count;
    }
    if (missing_count) {
        char known[320] = "";
        for (size_t q = 0; q < nh; ++q)
            list_add(known, sizeof known, mb_mesh_part_name(high, q));
        r = mb_error_set(err, MB_ERR_INPUT, "%zu low-poly part%s without a high-poly part: %s (the high poly's parts: %s; "
                         "suffixes low %s, high %s)", missing_count, missing_count == 1 ? "" : "s", missing, known,
                         low_suffixes, high_suffixes);
        goto done;
    }
    for (size_t t = 0; t < low->triangle_count; ++t)
        out->low_triangle_groups[t] = out->low_part_groups[low->triangle_parts ? low->triangle_parts[t] : 0];
    for (size_t t = 0; t < high->triangle_count; ++t)
        out->high_triangle_groups[t] = out->high_part_groups[high->triangle_parts ? high->triangle_parts[t] : 0];

done:
    free(pair_text);
    free(pairs);
    free(base_of_group);
    free(key_of_group);
    if (r != MB_OK)
        mb_part_groups_free(out);
    return r;
}

void mb_part_groups_free(mb_part_groups *g)
{
    if (!g)
        return;
    free(g->names);
    free(g->low_part_groups);
    free(g->high_part_groups);
    free(g->low_triangle_groups);
    free(g->high_triangle_groups);
    memset(g, 0, sizeof *g);
}
