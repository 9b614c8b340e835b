/* suggest.h - the edit distance under mb_closest_name's "did you mean" hints (core/suggest.c). */
#ifndef MB_CORE_SUGGEST_H
#define MB_CORE_SUGGEST_H

#include <stddef.h>

/* Edit distance (Levenshtein with adjacent transpositions, ASCII case ignored) between a and b. */
size_t mb_edit_distance(const char *a, const char *b);

#endif
