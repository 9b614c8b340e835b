/* reader.c - the mapped file, number parsing, growable arrays and errors the C mesh readers
 * share (see reader.h). */
#define _DEFAULT_SOURCE /* madvise(MADV_DONTNEED), which posix_madvise does not perform */
#include "mesh/reader.h"

#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

/* ------------------------------------------------------------------ the file */

mb_result mb_map_file(const char *path, mb_mapped_file *file, mb_error *err)
{
    memset(file, 0, sizeof *file);
    /* O_NONBLOCK: opening a FIFO must not wait for a writer; it is refused below. */
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0)
        return mb_error_set(err, MB_ERR_INPUT, "%s: cannot open: %s", path, strerror(errno));
    struct stat st;
    if (fstat(fd, &st) != 0) {
        int e = errno;
        close(fd);
        return mb_error_set(err, MB_ERR_INPUT, "%s: cannot read: %s", path, strerror(e));
    }
    if (!S_ISREG(st.st_mode)) {
        close(fd);
        return mb_error_set(err, MB_ERR_INPUT, "%s: %s, not a mesh file", path,
                            S_ISDIR(st.st_mode) ? "is a directory" : "is not a regular file");
    }
    if (st.st_size == 0) {
        close(fd);
        return mb_error_set(err, MB_ERR_INPUT, "%s: empty file", path);
    }
    if ((uint64_t)st.st_size > (uint64_t)SIZE_MAX) {
        close(fd);
        return mb_error_set(err, MB_ERR_INPUT, "%s: too large to map", path);
    }
    size_t size = (size_t)st.st_size;
    void *map = mmap(NULL, size, PROT_READ, MAP_PRIVATE, fd, 0);
    int e = errno;
    close(fd);
    if (map == MAP_FAILED)
        return mb_error_set(err, e == ENOMEM ? MB_ERR_NOMEM : MB_ERR_INPUT, "%s: cannot map the file: %s", path,
                            strerror(e));
    madvise(map, size, MADV_SEQUENTIAL);
    file->data = map;
    file->size = size;
    return MB_OK;
}

void mb_unmap_file(mb_mapped_file *file)
{
    if (file->data)
        munmap((void *)file->data, file->size);
    memset(file, 0, sizeof *file);
}

void mb_mapped_file_done(const mb_mapped_file *file, size_t from, size_t to)
{
    size_t page = (size_t)sysconf(_SC_PAGESIZE);
    uintptr_t base = (uintptr_t)file->data;
    uintptr_t lo = (base + from + page - 1) / page * page, hi = (base + to) / page * page;
    if (to <= file->size && hi > lo)
        madvise((void *)lo, hi - lo, MADV_DONTNEED);
}

/* ------------------------------------------------------------------ numbers */

locale_t mb_c_locale_new(void) { return newlocale(LC_ALL_MASK, "C", (locale_t)0); }

void mb_c_locale_free(locale_t c_locale)
{
    if (c_locale)
        freelocale(c_locale);
}

static const double exact_pow10[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                       1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

const char *mb_parse_double(const char *p, const char *end, locale_t c_locale, double *out)
{
    const char *start = p;
    int negative = 0;
    if (p < end && (*p == '+' || *p == '-')) {
        negative = *p == '-';
        ++p;
    }
    uint64_t mantissa = 0;
    int significant = 0, exponent = 0, any = 0, inexact = 0;
    for (; p < end && mb_is_digit(*p); ++p) {
        any = 1;
        if (significant < 19) {
            mantissa = 10 * mantissa + (uint64_t)(*p - '0');
            significant += mantissa != 0;
        } else {
            inexact = 1;
            ++exponent;
        }
    }
    if (p < end && *p == '.')
        for (++p; p < end && mb_is_digit(*p); ++p) {
            any = 1;
            if (significant < 19) {
                mantissa = 10 * mantissa + (uint64_t)(*p - '0');
                significant += mantissa != 0;
                --exponent;
            } else {
                inexact = 1;
            }
        }
    if (!any)
        return NULL;
    if (p < end && (*p == 'e' || *p == 'E')) {
        const char *q = p + 1;
        int eneg = 0;
        if (q < end && (*q == '+' || *q == '-')) {
            eneg = *q == '-';
            ++q;
        }
        if (q < end && mb_is_digit(*q)) { /* "1e" is the number 1 followed by junk, as for strtod */
            int e = 0;
            for (; q < end && mb_is_digit(*q); ++q)
                if (e < 100000)
                    e = 10 * e + (*q - '0');
            exponent += eneg ? -e : e;
            p = q;
        }
    }
    if (!inexact && mantissa <= (1ull << 53)) {
        double v;
        if (mantissa == 0)
            v = 0.0;
        else if (exponent >= 0 && exponent <= 22)
            v = (double)mantissa * exact_pow10[exponent];
        else if (exponent < 0 && exponent >= -22)
            v = (double)mantissa / exact_pow10[-exponent];
        else
            goto slow;
        *out = negative ? -v : v;
        return p;
    }
slow:;
    char buf[1024];
    size_t len = (size_t)(p - start);
    if (len >= sizeof buf)
        return NULL;
    memcpy(buf, start, len);
    buf[len] = '\0';
    locale_t previous = c_locale ? uselocale(c_locale) : (locale_t)0;
    char *stop;
    double v = strtod(buf, &stop);
    if (c_locale)
        uselocale(previous);
    if (stop != buf + len)
        return NULL;
    *out = v;
    return p;
}

/* ------------------------------------------------------------------ growable arrays */

int mb_grow_reserve(mb_grow *g, size_t elem_size, size_t n)
{
    if (n <= g->capacity)
        return 1;
    size_t cap = g->capacity < 16 ? 16 : g->capacity + g->capacity / 2;
    if (cap < n)
        cap = n;
    if (cap > SIZE_MAX / elem_size)
        return 0;
    void *p = realloc(g->data, cap * elem_size);
    if (!p)
        return 0;
    g->data = p;
    g->capacity = cap;
    return 1;
}

void mb_grow_free(mb_grow *g)
{
    free(g->data);
    memset(g, 0, sizeof *g);
}

void *mb_grow_take(mb_grow *g, size_t elem_size)
{
    size_t n = g->size ? g->size : 1;
    void *p = g->data;
    if (!p)
        p = malloc(n * elem_size);
    else if (g->capacity > n) {
        void *q = realloc(p, n * elem_size);
        if (q)
            p = q;
    }
    memset(g, 0, sizeof *g);
    return p;
}

/* ------------------------------------------------------------------ errors and results */

mb_result mb_reader_open(const char *path, mb_mesh *out, mb_mapped_file *file, mb_error *err)
{
    memset(out, 0, sizeof *out);
    return mb_map_file(path, file, err);
}

int mb_text_encoding_check(const char *path, const mb_mapped_file *file, mb_error *err)
{
    const unsigned char *d = (const unsigned char *)file->data;
    const size_t n = file->size;
    if (n >= 3 && d[0] == 0xEF && d[1] == 0xBB && d[2] == 0xBF)
        return 3;
    const char *what = NULL;
    if (n >= 4 && ((d[0] == 0xFF && d[1] == 0xFE && !d[2] && !d[3]) || (!d[0] && !d[1] && d[2] == 0xFE && d[3] == 0xFF)))
        what = "UTF-32";
    else if (n >= 2 && ((d[0] == 0xFF && d[1] == 0xFE) || (d[0] == 0xFE && d[1] == 0xFF)))
        what = "UTF-16";
    else
        for (size_t i = 0; i < n && i < 64 && !what; ++i)
            what = d[i] ? NULL : "UTF-16 or UTF-32 (NUL bytes among the first characters)";
    if (!what)
        return 0;
    mb_error_set(err, MB_ERR_INPUT, "%s: is %s text; save it as UTF-8 or ASCII (the format is plain text)", path,
                 what);
    return -1;
}

mb_result mb_reader_hand_over(mb_result r, mb_mesh *mesh, mb_mesh *out)
{
    if (r != MB_OK) {
        mb_mesh_free(mesh);
        return r;
    }
    *out = *mesh;
    return MB_OK;
}

mb_result mb_read_error_at(mb_error *err, const char *path, uint64_t line, const char *fmt, ...)
{
    char msg[768];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return mb_error_set(err, MB_ERR_INPUT, "%s:%llu: %s", path, (unsigned long long)line, msg);
}
