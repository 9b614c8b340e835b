/* output_guard.c - the overwrite rules of output_guard.h: list every file the inputs reference,
 * then refuse outputs that land on one of them or on a file maskbake did not write. */
#define _GNU_SOURCE /* memrchr */
#include "cli/output_guard.h"

#include "cli/file_digest.h"
#include "output/set.h"

#include <ctype.h>
#include <errno.h>
#include <jansson.h>
#include <limits.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

/* A file no output may replace: where it is (or would be created), and who names it. */
typedef struct guarded_file {
    char resolved[PATH_MAX];
    char *name;        /* as written in the referencing input, or the input's own path */
    const char *input; /* the input that references it; NULL when it is an input itself */
    const char *via;   /* the referenced file that names it (an OBJ's .mtl), or NULL */
} guarded_file;

typedef struct guard_list {
    guarded_file *files;
    size_t count, cap;
    int out_of_memory;
    mb_file_digests *digests; /* the hashes of the files read whole, or NULL */
} guard_list;

static void guard_list_free(guard_list *l)
{
    for (size_t i = 0; i < l->count; ++i)
        free(l->files[i].name);
    free(l->files);
    memset(l, 0, sizeof *l);
}

int mb_path_resolve(const char *path, char *out)
{
    if (realpath(path, out))
        return 1;
    char buf[PATH_MAX];
    size_t n = strlen(path);
    if (n == 0 || n >= sizeof buf)
        return 0;
    memcpy(buf, path, n + 1);
    while (n > 1 && buf[n - 1] == '/')
        buf[--n] = 0;
    char *slash = strrchr(buf, '/');
    const char *base = slash ? slash + 1 : buf;
    if (!slash && (!strcmp(base, ".") || !strcmp(base, "..")))
        return 0;
    char parent[PATH_MAX];
    if (!slash)
        strcpy(parent, ".");
    else if (slash == buf)
        strcpy(parent, "/");
    else {
        *slash = 0;
        strcpy(parent, buf);
    }
    if (!mb_path_resolve(parent, out))
        return 0;
    if (!strcmp(base, "."))
        return 1;
    if (!strcmp(base, "..")) {
        char *last = strrchr(out, '/');
        if (last && last != out)
            *last = 0;
        else
            strcpy(out, "/");
        return 1;
    }
    size_t len = strlen(out), base_len = strlen(base);
    if (len > 1)
        out[len++] = '/'; /* "/" is the one resolved path that ends in a slash */
    if (len + base_len + 1 > PATH_MAX)
        return 0;
    memcpy(out + len, base, base_len + 1);
    return 1;
}

/* Adds name (relative to dir unless absolute) as a file of input. An unresolvable name (too
 * long) is skipped: no output can be written at a path that long either. */
static void add_file(guard_list *l, const char *dir, const char *name, const char *input,
                     const char *via)
{
    if (!*name || l->out_of_memory)
        return;
    char joined[PATH_MAX];
    if (name[0] == '/' || !dir)
        snprintf(joined, sizeof joined, "%s", name);
    else if (snprintf(joined, sizeof joined, "%s/%s", dir, name) >= (int)sizeof joined)
        return;
    if (l->count == l->cap) {
        size_t cap = l->cap ? 2 * l->cap : 16;
        guarded_file *grown = realloc(l->files, cap * sizeof *grown);
        if (!grown) {
            l->out_of_memory = 1;
            return;
        }
        l->files = grown;
        l->cap = cap;
    }
    guarded_file *f = &l->files[l->count];
    if (!mb_path_resolve(joined, f->resolved))
        return;
    if (!(f->name = strdup(name))) {
        l->out_of_memory = 1;
        return;
    }
    f->input = input;
    f->via = via;
    ++l->count;
}

/* The directory part of path ("." when there is none), in out. */
static void dir_of(const char *path, char out[PATH_MAX])
{
    const char *slash = strrchr(path, '/');
    if (!slash)
        strcpy(out, ".");
    else if (slash == path)
        strcpy(out, "/");
    else
        snprintf(out, PATH_MAX, "%.*s", (int)(slash - path), path);
}

static const char *base_of(const char *path)
{
    const char *slash = strrchr(path, '/');
    return slash ? slash + 1 : path;
}

static int has_ext(const char *path, const char *ext)
{
    size_t n = strlen(path), e = strlen(ext);
    return n > e && !strcasecmp(path + n - e, ext);
}

/* ---------------------------------------------------------------- glTF and GLB */

/* A URI with a scheme (data:, http:, file:) names no file beside the glTF (RFC 3986: a letter,
 * then letters, digits, + - ., then ':'). */
static int has_uri_scheme(const char *uri)
{
    if (!isalpha((unsigned char)uri[0]))
        return 0;
    const char *p = uri + 1;
    while (isalnum((unsigned char)*p) || *p == '+' || *p == '-' || *p == '.')
        ++p;
    return *p == ':';
}

static int hex_value(char c)
{
    return c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10
           : c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1;
}

/* Percent-decodes uri into out; a '%' not followed by two hex digits stays as it is. */
static void percent_decode(const char *uri, char out[PATH_MAX])
{
    size_t o = 0;
    for (const char *p = uri; *p && o + 1 < PATH_MAX; ++p) {
        int hi, lo;
        if (p[0] == '%' && (hi = hex_value(p[1])) >= 0 && (lo = hex_value(p[2])) >= 0) {
            out[o++] = (char)(hi * 16 + lo);
            p += 2;
        } else {
            out[o++] = *p;
        }
    }
    out[o] = 0;
}

/* Adds the buffers[].uri and images[].uri of a glTF JSON document that name files. */
static void add_gltf_json_files(guard_list *l, json_t *root, const char *input)
{
    static const char *const arrays[] = {"buffers", "images"};
    char dir[PATH_MAX], name[PATH_MAX];
    dir_of(input, dir);
    for (size_t a = 0; a < sizeof arrays / sizeof arrays[0]; ++a) {
        json_t *items = json_object_get(root, arrays[a]), *item;
        size_t i;
        json_array_foreach(items, i, item) {
            const char *uri = json_string_value(json_object_get(item, "uri"));
            if (!uri || has_uri_scheme(uri))
                continue;
            percent_decode(uri, name);
            add_file(l, dir, name, input, NULL);
        }
    }
}

/* Parses JSON text (a UTF-8 byte-order mark allowed, as tinygltf allows it). */
static mb_result parse_gltf_json(guard_list *l, const char *text, size_t size, const char *input,
                                 mb_error *err)
{
    if (size >= 3 && !memcmp(text, "\xEF\xBB\xBF", 3)) {
        text += 3;
        size -= 3;
    }
    json_error_t jerr;
    json_t *root = json_loadb(text, size, 0, &jerr);
    if (!json_is_object(root)) {
        json_decref(root);
        return mb_error_set(err, MB_ERR_INPUT,
                            "%s: cannot list the files it references (line %d: %s)", input,
                            jerr.line, root ? "not a JSON object" : jerr.text);
    }
    add_gltf_json_files(l, root, input);
    json_decref(root);
    return MB_OK;
}

/* Reads size bytes at offset of f into a new buffer; NULL on a short read or no memory. */
static char *read_bytes(FILE *f, long offset, size_t size)
{
    char *buf = malloc(size ? size : 1);
    if (!buf)
        return NULL;
    if (fseek(f, offset, SEEK_SET) != 0 || fread(buf, 1, size, f) != size) {
        free(buf);
        return NULL;
    }
    return buf;
}

/* fopen for reading that skips anything but a regular file: opening a FIFO would wait for a
 * writer, and the mesh loader reports such inputs itself. */
static FILE *open_regular(const char *path)
{
    struct stat st;
    if (stat(path, &st) != 0 || !S_ISREG(st.st_mode))
        return NULL;
    return fopen(path, "rb");
}

static uint32_t le32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static mb_result add_gltf_files(guard_list *l, const char *input, mb_error *err)
{
    FILE *f = open_regular(input);
    if (!f)
        return MB_OK; /* the loader reports an unreadable input */
    mb_result r = MB_OK;
    char *text = NULL;
    if (fseek(f, 0, SEEK_END) != 0) {
        r = mb_error_set(err, MB_ERR_INPUT, "%s: cannot read: %s", input, strerror(errno));
        goto done;
    }
    long size = ftell(f);
    if (size < 0 || !(text = read_bytes(f, 0, (size_t)size))) {
        r = mb_error_set(err, MB_ERR_INPUT, "%s: cannot read the whole file", input);
        goto done;
    }
    r = parse_gltf_json(l, text, (size_t)size, input, err);
done:
    free(text);
    fclose(f);
    return r;
}

/* A GLB: 12-byte header ("glTF", version 2, length), then the JSON chunk (length, "JSON"). */
static mb_result add_glb_files(guard_list *l, const char *input, mb_error *err)
{
    FILE *f = open_regular(input);
    if (!f)
        return MB_OK;
    mb_result r = MB_OK;
    unsigned char head[20];
    char *json = NULL;
    if (fread(head, 1, sizeof head, f) != sizeof head || memcmp(head, "glTF", 4) ||
        le32(head + 16) != 0x4E4F534Au) {
        r = mb_error_set(err, MB_ERR_INPUT,
                         "%s: not a GLB with a JSON chunk; cannot list the files it references", input);
    } else if (!(json = read_bytes(f, 20, le32(head + 12)))) {
        r = mb_error_set(err, MB_ERR_INPUT,
                         "%s: the JSON chunk (%lu bytes) is truncated; cannot list the files it references",
                         input, (unsigned long)le32(head + 12));
    } else {
        r = parse_gltf_json(l, json, le32(head + 12), input, err);
    }
    free(json);
    fclose(f);
    return r;
}

/* ---------------------------------------------------------------- line-based formats */

/* Called with each line (no newline, cut at LINE_KEEP bytes); a nonzero return stops. */
typedef int (*line_fn)(void *user, const char *line, size_t len);

enum { CHUNK_BYTES = 1 << 20, LINE_KEEP = 4096 };

/* Whether needle occurs in [p, p + len): memchr for its first byte, which in an OBJ sculpt's
 * numbers ("mtllib"'s m) hardly ever occurs, so a 489 MB OBJ is passed in a third of
 * memmem's time. */
static int has_needle(const char *p, size_t len, const char *needle, size_t needle_len)
{
    const char *end = p + len;
    while (end - p >= (ptrdiff_t)needle_len && (p = memchr(p, needle[0], (size_t)(end - p) - needle_len + 1))) {
        if (!memcmp(p, needle, needle_len))
            return 1;
        ++p;
    }
    return 0;
}

/* Streams path line by line in 1 MiB chunks (OBJ sculpts run to hundreds of MB, and a
 * statement may sit anywhere). Only a line's first LINE_KEEP bytes are passed on, which holds
 * every statement read here. With a needle, a chunk's whole lines are passed on only when the
 * needle occurs in them: fn must ignore every line without it. A file read to its end is
 * hashed on the way into l's digests, for the stamp. Returns 0 when the file cannot be opened
 * or memory runs out. */
static int for_each_line(guard_list *l, const char *path, line_fn fn, void *user, const char *needle)
{
    FILE *f = open_regular(path);
    if (!f)
        return 0;
    char *buf = malloc(CHUNK_BYTES + LINE_KEEP);
    struct stat st;
    XXH3_state_t *hash = l->digests && fstat(fileno(f), &st) == 0 ? XXH3_createState() : NULL;
    if (!buf) {
        XXH3_freeState(hash);
        fclose(f);
        return 0;
    }
    if (hash)
        XXH3_64bits_reset(hash);
    const size_t needle_len = needle ? strlen(needle) : 0;
    size_t carry = 0; /* bytes of an unfinished line kept at buf's start */
    int skipping = 0; /* inside a line already passed on (cut at LINE_KEEP): drop to its end */
    int stop = 0;
    for (;;) {
        size_t got = fread(buf + carry, 1, CHUNK_BYTES, f);
        int eof = got == 0;
        if (hash)
            XXH3_64bits_update(hash, buf + carry, got);
        char *p = buf, *end = buf + carry + got;
        carry = 0;
        if (skipping) {
            char *nl = memchr(p, '\n', (size_t)(end - p));
            if (!nl) {
                if (eof)
                    break;
                continue;
            }
            p = nl + 1;
            skipping = 0;
        }
        if (needle) {
            char *last = memrchr(p, '\n', (size_t)(end - p));
            if (last && !has_needle(p, (size_t)(last - p), needle, needle_len))
                p = last + 1;
        }
        while (p < end && !stop) {
            char *nl = memchr(p, '\n', (size_t)(end - p));
            size_t len = (size_t)((nl ? nl : end) - p);
            if (!nl && !eof && len < LINE_KEEP) {
                memmove(buf, p, len); /* finish this line with the next chunk */
                carry = len;
                break;
            }
            stop = fn(user, p, len < LINE_KEEP ? len : LINE_KEEP);
            if (!nl) {
                skipping = !eof;
                break;
            }
            p = nl + 1;
        }
        if (eof || stop)
            break;
    }
    if (hash && !stop && !ferror(f))
        mb_file_digests_add(l->digests, &st, XXH3_64bits_digest(hash));
    XXH3_freeState(hash);
    free(buf);
    fclose(f);
    return 1;
}

/* The line's words: whitespace-separated, at most MAX_WORDS, each a [begin, end) range. */
enum { MAX_WORDS = 64 };
typedef struct words {
    const char *begin[MAX_WORDS], *end[MAX_WORDS];
    int count;
    const char *line_end;
} words;

static void split_words(const char *line, size_t len, words *w)
{
    const char *p = line, *end = line + len;
    while (end > p && (end[-1] == '\r' || isspace((unsigned char)end[-1])))
        --end;
    w->count = 0;
    w->line_end = end;
    while (p < end && w->count < MAX_WORDS) {
        while (p < end && isspace((unsigned char)*p))
            ++p;
        if (p == end)
            break;
        w->begin[w->count] = p;
        while (p < end && !isspace((unsigned char)*p))
            ++p;
        w->end[w->count++] = p;
    }
}

static int word_is(const words *w, int i, const char *text)
{
    size_t n = (size_t)(w->end[i] - w->begin[i]);
    return strlen(text) == n && !strncasecmp(w->begin[i], text, n);
}

/* Adds name, and its slash-separated reading when a Windows exporter wrote backslashes. */
static void add_name(guard_list *l, const char *dir, const char *b, const char *e,
                     const char *input, const char *via)
{
    char name[PATH_MAX];
    snprintf(name, sizeof name, "%.*s", (int)(e - b), b);
    add_file(l, dir, name, input, via);
    if (strchr(name, '\\')) {
        for (char *c = name; *c; ++c)
            if (*c == '\\')
                *c = '/';
        add_file(l, dir, name, input, via);
    }
}

/* Adds the file named by words [first, count): the rest of the line (names may hold spaces)
 * and, when that is several words, each word alone too, since both readings occur (OBJ allows
 * several mtllib files on one line; Blender writes names with spaces). */
static void add_named_files(guard_list *l, const char *dir, const words *w, int first,
                            const char *input, const char *via)
{
    if (first >= w->count)
        return;
    add_name(l, dir, w->begin[first], w->line_end, input, via);
    for (int i = first; w->count - first > 1 && i < w->count; ++i)
        add_name(l, dir, w->begin[i], w->end[i], input, via);
}

typedef struct line_scan {
    guard_list *list;
    const char *input, *via;
    char dir[PATH_MAX];
} line_scan;

static int obj_line(void *user, const char *line, size_t len)
{
    line_scan *s = user;
    size_t i = 0;
    while (i < len && (line[i] == ' ' || line[i] == '\t'))
        ++i;
    if (len - i < 7 || strncmp(line + i, "mtllib", 6))
        return 0; /* nearly every line of a sculpt: v, vt, vn, f; the loader reads "mtllib" as spelt */
    words w;
    split_words(line, len, &w);
    if (w.count >= 2 && word_is(&w, 0, "mtllib"))
        add_named_files(s->list, s->dir, &w, 1, s->input, NULL);
    return 0;
}

static int is_number(const char *b, const char *e)
{
    char tmp[64];
    if (e - b <= 0 || e - b >= (long)sizeof tmp)
        return 0;
    memcpy(tmp, b, (size_t)(e - b));
    tmp[e - b] = 0;
    char *end;
    strtod(tmp, &end);
    return *end == 0;
}

/* A texture statement of a .mtl: `map_Kd [-options] file`. Options take one value, except
 * -mm (two) and -o/-s/-t (up to three numbers); an unknown option's numbers are skipped. */
static int mtl_line(void *user, const char *line, size_t len)
{
    static const char *const statements[] = {"bump", "disp", "decal", "refl", "norm"};
    static const char *const one_value[] = {"-blendu", "-blendv", "-boost", "-cc", "-clamp",
                                            "-bm", "-texres", "-imfchan", "-type"};
    line_scan *s = user;
    words w;
    split_words(line, len, &w);
    if (w.count < 2)
        return 0;
    int texture = w.end[0] - w.begin[0] > 4 && !strncasecmp(w.begin[0], "map_", 4);
    for (size_t i = 0; !texture && i < sizeof statements / sizeof statements[0]; ++i)
        texture = word_is(&w, 0, statements[i]);
    if (!texture)
        return 0;
    int i = 1;
    while (i < w.count - 1 && w.begin[i][0] == '-') {
        int values = word_is(&w, i, "-mm") ? 2 : 0, numbers = 0;
        for (size_t k = 0; k < sizeof one_value / sizeof one_value[0]; ++k)
            values = word_is(&w, i, one_value[k]) ? 1 : values;
        if (!values)
            numbers = word_is(&w, i, "-o") || word_is(&w, i, "-s") || word_is(&w, i, "-t") ? 3 : 64;
        ++i;
        for (; values > 0 && i < w.count - 1; --values)
            ++i;
        for (; numbers > 0 && i < w.count - 1 && is_number(w.begin[i], w.end[i]); --numbers)
            ++i;
    }
    add_named_files(s->list, s->dir, &w, i, s->input, s->via);
    return 0;
}

/* MeshLab and others name a PLY's texture in the header: `comment TextureFile tex.png`. */
static int ply_header_line(void *user, const char *line, size_t len)
{
    line_scan *s = user;
    words w;
    split_words(line, len, &w);
    if (w.count >= 1 && word_is(&w, 0, "end_header"))
        return 1;
    if (w.count >= 3 && word_is(&w, 0, "comment") && word_is(&w, 1, "TextureFile"))
        add_named_files(s->list, s->dir, &w, 2, s->input, NULL);
    return 0;
}

static void add_obj_files(guard_list *l, const char *input)
{
    line_scan s = {l, input, NULL, {0}};
    dir_of(input, s.dir);
    size_t first = l->count;
    for_each_line(l, input, obj_line, &s, "mtllib");
    /* The .mtl files just added, each scanned for its texture maps. A map is relative to the
     * .mtl as the OBJ names it (not to a symlink's target). */
    size_t last = l->count;
    for (size_t i = first; i < last; ++i) {
        const char *name = l->files[i].name;
        char path[PATH_MAX];
        if (snprintf(path, sizeof path, "%s/%s", name[0] == '/' ? "" : s.dir, name) >= (int)sizeof path)
            continue;
        line_scan m = {l, input, name, {0}};
        dir_of(path, m.dir);
        for_each_line(l, path, mtl_line, &m, NULL);
    }
}

static mb_result add_referenced_files(guard_list *l, const char *input, mb_error *err)
{
    if (has_ext(input, ".gltf"))
        return add_gltf_files(l, input, err);
    if (has_ext(input, ".glb"))
        return add_glb_files(l, input, err);
    if (has_ext(input, ".obj"))
        add_obj_files(l, input);
    else if (has_ext(input, ".ply")) {
        line_scan s = {l, input, NULL, {0}};
        dir_of(input, s.dir);
        for_each_line(l, input, ply_header_line, &s, NULL);
    }
    return MB_OK;
}

/* ---------------------------------------------------------------- the two rules */

/* Rule 1 for the files listed so far. */
static mb_result check_collisions(const guard_list *l, const char *const *outputs, size_t count,
                                  mb_error *err)
{
    for (size_t o = 0; o < count; ++o) {
        char out[PATH_MAX];
        if (!outputs[o] || !mb_path_resolve(outputs[o], out))
            continue;
        for (size_t i = 0; i < l->count; ++i) {
            const guarded_file *f = &l->files[i];
            if (strcmp(out, f->resolved))
                continue;
            if (!f->input)
                return mb_error_set(err, MB_ERR_USAGE,
                                    "%s: the output would overwrite the input %s; write the outputs elsewhere",
                                    outputs[o], f->name);
            return mb_error_set(err, MB_ERR_USAGE,
                                "%s: the output would overwrite %s, which the input %s references%s%s%s; "
                                "write the outputs elsewhere",
                                outputs[o], f->name, f->input, f->via ? " (through " : "",
                                f->via ? f->via : "", f->via ? ")" : "");
        }
    }
    return MB_OK;
}

static int newer(const struct timespec *a, const struct timespec *b)
{
    return a->tv_sec > b->tv_sec || (a->tv_sec == b->tv_sec && a->tv_nsec > b->tv_nsec);
}

typedef enum ownership { NOT_LISTED, CHANGED_SINCE, WRITTEN_BY_BAKE } ownership;

/* Whether maskbake owns path: the folder's record of its output sets lists it with its bytes
 * (output/set.h). A folder without a record, baked by an older maskbake, is judged by its
 * report.json: a maskbake report that lists path's file name, and the file (st) not newer. */
static ownership bake_ownership(const char *path, const struct stat *st)
{
    char dir[PATH_MAX], report[PATH_MAX];
    dir_of(path, dir);
    struct stat rst;
    if (snprintf(report, sizeof report, "%s/" MB_OUTPUT_RECORD, dir) >= (int)sizeof report)
        return NOT_LISTED;
    if (lstat(report, &rst) == 0) {
        mb_output_owner own = mb_output_dir_owner(dir, base_of(path), NULL);
        return own == MB_OUTPUT_OWNED ? WRITTEN_BY_BAKE : own == MB_OUTPUT_CHANGED ? CHANGED_SINCE : NOT_LISTED;
    }
    if (snprintf(report, sizeof report, "%s/report.json", dir) >= (int)sizeof report)
        return NOT_LISTED;
    if (stat(report, &rst) != 0 || !S_ISREG(rst.st_mode))
        return NOT_LISTED;
    json_t *root = json_load_file(report, 0, NULL);
    json_t *outputs = json_object_get(root, "outputs"), *item;
    ownership own = NOT_LISTED;
    size_t i;
    if (json_is_string(json_object_get(root, "version")) && json_is_array(outputs))
        json_array_foreach(outputs, i, item) {
            const char *listed = json_string_value(item);
            if (listed && !strcmp(base_of(listed), base_of(path))) {
                own = newer(&st->st_mtim, &rst.st_mtim) ? CHANGED_SINCE : WRITTEN_BY_BAKE;
                break;
            }
        }
    json_decref(root);
    return own;
}

mb_result mb_output_guard_replacements(const char *const *outputs, size_t count, mb_error *err)
{
    size_t blocked = 0, first = 0;
    ownership first_own = NOT_LISTED;
    for (size_t o = 0; o < count; ++o) {
        struct stat st;
        char dir[PATH_MAX];
        if (!outputs[o])
            continue;
        dir_of(outputs[o], dir);
        mb_result r = mb_output_dir_recover(dir, err); /* an interrupted commit is finished first */
        if (r != MB_OK)
            return r;
        if (lstat(outputs[o], &st) != 0)
            continue; /* nothing there */
        ownership own = NOT_LISTED; /* a directory or a dangling symlink is never a bake's */
        if (stat(outputs[o], &st) == 0 && S_ISREG(st.st_mode))
            own = bake_ownership(outputs[o], &st);
        if (own == WRITTEN_BY_BAKE)
            continue;
        if (blocked++ == 0) {
            first = o;
            first_own = own;
        }
    }
    if (!blocked)
        return MB_OK;
    char more[64] = "";
    if (blocked > 1)
        snprintf(more, sizeof more, " (and %zu more output%s)", blocked - 1, blocked > 2 ? "s" : "");
    return mb_error_set(err, MB_ERR_OUTPUT,
                        first_own == CHANGED_SINCE
                            ? "%s: changed since the maskbake bake that wrote it (not the bytes it "
                              "recorded)%s; use --force to replace it"
                            : "%s: exists and maskbake did not write it (no record of it beside it)%s; "
                              "use --force to replace it",
                        outputs[first], more);
}

mb_result mb_output_guard_check(const char *const *inputs, size_t input_count,
                                const char *const *outputs, size_t output_count, int force,
                                mb_file_digests *digests, mb_error *err)
{
    guard_list l = {0};
    l.digests = digests;
    mb_result r = MB_OK;
    /* The inputs themselves first, so an output named like an input is refused even when the
     * input cannot be parsed (a mesh with the wrong extension). */
    for (size_t i = 0; i < input_count; ++i)
        if (inputs[i])
            add_file(&l, NULL, inputs[i], NULL, NULL);
    if (!l.out_of_memory && (r = check_collisions(&l, outputs, output_count, err)) != MB_OK)
        goto done;
    for (size_t i = 0; i < input_count && r == MB_OK; ++i)
        if (inputs[i])
            r = add_referenced_files(&l, inputs[i], err);
    if (r != MB_OK)
        goto done;
    if (l.out_of_memory) {
        r = mb_error_set(err, MB_ERR_NOMEM, "out of memory listing the files the inputs reference");
        goto done;
    }
    if ((r = check_collisions(&l, outputs, output_count, err)) != MB_OK)
        goto done;
    if (!force)
        r = mb_output_guard_replacements(outputs, output_count, err);
done:
    guard_list_free(&l);
    return r;
}
