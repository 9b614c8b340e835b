/* suggest.c - edit distance and the closest name, for "did you mean" hints in error messages. */
#include "core/suggest.h"
#include "maskbake.h"

#include <ctype.h>
#include <stdlib.h>
#include <string.h>

/* Names in hints are short; longer words are compared on their first 127 characters. */
#define MB_SUGGEST_MAX 127

size_t mb_edit_distance(const char *a, const char *b)
{
    size_t n = strlen(a), m = strlen(b);
    if (n > MB_SUGGEST_MAX)
        n = MB_SUGGEST_MAX;
    if (m > MB_SUGGEST_MAX)
        m = MB_SUGGEST_MAX;
    /* Three rows of the optimal-string-alignment table: i - 2, i - 1 and i. */
    size_t rows[3][MB_SUGGEST_MAX + 1];
    for (size_t j = 0; j <= m; ++j)
        rows[0][j] = j;
    for (size_t i = 1; i <= n; ++i) {
        size_t *cur = rows[i % 3], *prev = rows[(i + 2) % 3], *prev2 = rows[(i + 1) % 3];
        cur[0] = i;
        const int ca = tolower((unsigned char)a[i - 1]);
        for (size_t j = 1; j <= m; ++j) {
            const int cb = tolower((unsigned char)b[j - 1]);
            size_t best = prev[j - 1] + (ca != cb);
            if (prev[j] + 1 < best)
                best = prev[j] + 1;
            if (cur[j - 1] + 1 < best)
                best = cur[j - 1] + 1;
            if (i > 1 && j > 1 && ca == tolower((unsigned char)b[j - 2]) &&
                tolower((unsigned char)a[i - 2]) == cb && prev2[j - 2] + 1 < best)
                best = prev2[j - 2] + 1;
            cur[j] = best;
        }
    }
    return n == 0 ? m : rows[n % 3][m];
}

const char *mb_closest_name_within(const char *word, const char *const *names, size_t count, size_t max_edits)
{
    if (!word)
        return NULL;
    const char *best = NULL;
    size_t best_d = (size_t)-1;
    for (size_t i = 0; i < count; ++i) {
        size_t d = mb_edit_distance(word, names[i]);
        if (d < best_d) {
            best_d = d;
            best = names[i];
        }
    }
    return best && best_d <= max_edits ? best : NULL;
}

const char *mb_closest_name(const char *word, const char *const *names, size_t count)
{
    if (!word || !*word)
        return NULL;
    const size_t len = strlen(word);
    size_t limit = len < 5 ? 1 : len <= 8 ? 2 : 3;
    if (limit >= len)
        limit = len - 1; /* fewer edits than the word has letters */
    return mb_closest_name_within(word, names, count, limit);
}
