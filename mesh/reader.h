/* reader.h - what the C mesh readers share (internal to mesh/): the file mapped into memory,
 * exact decimal number parsing, growable arrays and "file:line: problem" errors; and the
 * readers themselves (load_obj.c, load_ply.c, load_off.c, load_stl.c).
 *
 * Every reader fills an mb_mesh straight from the file bytes: double positions, per-corner
 * UVs flipped to glTF's top-left convention (v' = 1 - v), polygons fan-triangulated and
 * counted in polygons_split. A reader refuses what it cannot read exactly (truncation, counts
 * larger than the file can hold, indices out of range, malformed numbers) with MB_ERR_INPUT and
 * one line naming the file and, for text formats, the line. It does not run mb_mesh_validate;
 * mb_mesh_load does. On failure *out is zeroed. */
#ifndef MB_MESH_READER_H
#define MB_MESH_READER_H

#include "maskbake.h"

#include <locale.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* threads: how many parts the OBJ is parsed in at once (0: OpenMP's default); the mesh does not
 * depend on it. opts (may be NULL) only carries the warning callback: what a file says that the
 * reader reads past (mb_load_warn, one warning a rule, naming its first place). */
mb_result mb_obj_load(const char *path, const mb_load_options *opts, int threads, int flat_shading, int skip_uvs,
                      mb_mesh *out, mb_error *err);
mb_result mb_ply_load(const char *path, const mb_load_options *opts, mb_mesh *out, mb_error *err);
mb_result mb_off_load(const char *path, const mb_load_options *opts, mb_mesh *out, mb_error *err);
mb_result mb_stl_load(const char *path, const mb_load_options *opts, mb_mesh *out, mb_error *err);

/* ------------------------------------------------------------------ the file */

/* A regular file's bytes, mapped read-only (data is NULL only for a failed map). */
typedef struct mb_mapped_file {
    const char *data;
    size_t size;
} mb_mapped_file;

/* Maps path. MB_ERR_INPUT "path: ..." for files that cannot be opened, are not regular files
 * (directories, FIFOs: never blocks on them) or are empty. */
mb_result mb_map_file(const char *path, mb_mapped_file *file, mb_error *err);

/* Unmaps; safe on a zeroed or already unmapped file. */
void mb_unmap_file(mb_mapped_file *file);

/* Tells the kernel the whole pages inside [from, to) will not be read again, so they leave this
 * process's resident set (they stay in the page cache). Purely a memory hint. */
void mb_mapped_file_done(const mb_mapped_file *file, size_t from, size_t to);

/* ------------------------------------------------------------------ text */

static inline int mb_is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }
static inline int mb_is_space(char c) { return mb_is_blank(c) || c == '\n'; }
static inline int mb_is_digit(char c) { return (unsigned)(c - '0') < 10u; }

/* The "C" locale for the rare numbers strtod has to convert (newlocale; freed with
 * freelocale), so a host application's LC_NUMERIC never changes what a file means. Returns
 * (locale_t)0 when it cannot be created. */
locale_t mb_c_locale_new(void);

/* Frees a locale from mb_c_locale_new; (locale_t)0 is ignored. */
void mb_c_locale_free(locale_t c_locale);

/* Parses a decimal number starting exactly at p and ending before end:
 * [+-] digits [. digits] [(e|E) [+-] digits], or [+-] . digits ..., at least one mantissa digit
 * ("nan", "inf" and hex are not numbers). Returns the first character after it, or NULL when p
 * does not start with a number. *out is the correctly rounded double, bit for bit what strtod
 * gives in the "C" locale: mantissas of up to 19 significant digits below 2^53 with a power of
 * ten up to 22 are converted exactly by one multiplication or division of two exact doubles
 * (Clinger's fast path); anything longer goes to strtod under c_locale. Overflow gives +-inf. */
const char *mb_parse_double(const char *p, const char *end, locale_t c_locale, double *out);

/* Parses [+-] digits at p (before end) into *out; NULL when there is no digit or the value
 * does not fit in [-2^62, 2^62]. Inline: an OBJ face line calls it for every index. */
static inline const char *mb_parse_int(const char *p, const char *end, long long *out)
{
    int negative = 0;
    if (p < end && (*p == '+' || *p == '-')) {
        negative = *p == '-';
        ++p;
    }
    if (p == end || !mb_is_digit(*p))
        return NULL;
    unsigned long long v = 0;
    for (; p < end && mb_is_digit(*p); ++p) {
        v = 10 * v + (unsigned)(*p - '0');
        if (v > (1ull << 62))
            return NULL;
    }
    *out = negative ? -(long long)v : (long long)v;
    return p;
}

/* ------------------------------------------------------------------ growable arrays */

/* A malloc'd array of elements of one size; its data can be handed to an mb_mesh as is. */
typedef struct mb_grow {
    void *data;
    size_t size, capacity; /* in elements */
} mb_grow;

/* Makes room for at least n elements of elem_size bytes in total; 0 when memory runs out (the
 * array is unchanged then). Capacity grows geometrically. */
int mb_grow_reserve(mb_grow *g, size_t elem_size, size_t n);

/* Room for k more elements; returns a pointer to the first new one (size grows by k), or NULL
 * when memory runs out. */
static inline void *mb_grow_push(mb_grow *g, size_t elem_size, size_t k)
{
    if (g->size + k > g->capacity && !mb_grow_reserve(g, elem_size, g->size + k))
        return NULL;
    void *p = (char *)g->data + g->size * elem_size;
    g->size += k;
    return p;
}

/* Releases the array and zeroes it. */
void mb_grow_free(mb_grow *g);

/* Shrinks the allocation to the size (at least one element), returns the data and zeroes g:
 * the caller owns the result, which is never NULL unless memory runs out. */
void *mb_grow_take(mb_grow *g, size_t elem_size);

/* ------------------------------------------------------------------ errors and results */

/* A reader's first step: zeroes *out and maps path (mb_map_file). */
mb_result mb_reader_open(const char *path, mb_mesh *out, mb_mapped_file *file, mb_error *err);

/* The text encoding of a text mesh file's first bytes: returns the bytes of a UTF-8 byte-order
 * mark to skip (3, or 0), or -1 with MB_ERR_INPUT "path: ..." in err for UTF-16 or UTF-32 text
 * (a byte-order mark, or NUL bytes among the first characters), which the ASCII parsers would
 * otherwise read as lines of nothing. */
int mb_text_encoding_check(const char *path, const mb_mapped_file *file, mb_error *err);

/* A reader's last step: on MB_OK moves *mesh into *out, otherwise frees *mesh (and leaves
 * *out zeroed, as it was). Returns r. */
mb_result mb_reader_hand_over(mb_result r, mb_mesh *mesh, mb_mesh *out);

/* MB_ERR_INPUT with "path:line: <message>" (line counts from 1). */
mb_result mb_read_error_at(mb_error *err, const char *path, uint64_t line, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

/* A bottom-left-origin v in glTF's top-left convention; one definition for every reader. */
static inline float mb_flip_v(float v) { return 1.0f - v; }

#endif
