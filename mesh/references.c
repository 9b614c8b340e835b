/* references.c - the files a mesh file references (references.h): glTF and GLB URIs from their
 * JSON, OBJ mtllib lines and the maps of those .mtl files, a PLY header's TextureFile. */
#define _GNU_SOURCE /* memrchr */
#include "mesh/references.h"
#include "mesh/mesh_format.h"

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

typedef struct ref_list {
    mb_mesh_references *refs;
    int out_of_memory;
    mb_file_digests *digests; /* the hashes of the files read whole, or NULL */
} ref_list;

void mb_mesh_references_free(mb_mesh_references *refs)
{
    for (size_t i = 0; i < refs->count; ++i) {
        free(refs->items[i].path);
        free(refs->items[i].name);
    }
    free(refs->items);
    memset(refs, 0, sizeof *refs);
}

int mb_reference_join(const char *dir, const char *name, char out[PATH_MAX])
{
    if (name[0] == '/' || !dir)
        return snprintf(out, PATH_MAX, "%s", name) < PATH_MAX;
    return snprintf(out, PATH_MAX, "%s/%s", dir, name) < PATH_MAX;
}

/* Adds name (relative to dir unless absolute) as a file named by the file at index via (-1:
 * the mesh file). A name too long to join is skipped: no file can be opened at it either. */
static void add_file(ref_list *l, const char *dir, const char *name, int via)
{
    mb_mesh_references *r = l->refs;
    if (!*name || l->out_of_memory)
        return;
    char joined[PATH_MAX];
    if (!mb_reference_join(dir, name, joined))
        return;
    if (r->count == r->capacity) {
        size_t cap = r->capacity ? 2 * r->capacity : 16;
        mb_mesh_reference *grown = realloc(r->items, cap * sizeof *grown);
        if (!grown) {
            l->out_of_memory = 1;
            return;
        }
        r->items = grown;
        r->capacity = cap;
    }
    mb_mesh_reference *f = &r->items[r->count];
    f->path = strdup(joined);
    f->name = strdup(name);
    f->via = via;
    if (!f->path || !f->name) {
        free(f->path);
        free(f->name);
        l->out_of_memory = 1;
        return;
    }
    ++r->count;
}

void mb_reference_dir(const char *path, char out[PATH_MAX])
{
    const char *slash = strrchr(path, '/');
    if (!slash)
        strcpy(out, ".");
    else if (slash == path)
        strcpy(out, "/");
    else
        snprintf(out, PATH_MAX, "%.*s", (int)(slash - path), path);
}

static int has_ext(const char *path, const char *ext)
{
    size_t n = strlen(path), e = strlen(ext);
    return n > e && !strcasecmp(path + n - e, ext);
}

/* Records the hash of the file *st describes with the names it added (the items from first on). */
static void record_names(ref_list *l, size_t first, const struct stat *st, uint64_t hash)
{
    size_t size = 0;
    for (size_t i = first; i < l->refs->count; ++i)
        size += strlen(l->refs->items[i].name) + 1;
    char *names = malloc(size ? size : 1);
    if (!names)
        return; /* not recorded: read again if asked */
    size_t at = 0;
    for (size_t i = first; i < l->refs->count; ++i) {
        const size_t n = strlen(l->refs->items[i].name) + 1;
        memcpy(names + at, l->refs->items[i].name, n);
        at += n;
    }
    mb_file_digests_add(l->digests, st, hash, l->out_of_memory ? NULL : names, size);
    free(names);
}

/* When the record holds the file *st describes with its names, adds them as they were (relative
 * to dir, named by via) and returns 1: the file is not read again. */
static int replay_names(ref_list *l, const struct stat *st, const char *dir, int via)
{
    const mb_file_digest *known = mb_file_digests_find(l->digests, st);
    if (!known || !known->has_names)
        return 0;
    for (size_t at = 0; at < known->names_size; at += strlen(known->names + at) + 1)
        add_file(l, dir, known->names + at, via);
    return 1;
}

/* Hashes the rest of f into hash (NULL: nothing to do); 0 on a read error. A scan that needs
 * only a file's start reads on when the hash is wanted, so that nothing reads it again. */
static int hash_rest(FILE *f, XXH3_state_t *hash)
{
    if (!hash)
        return 1;
    enum { REST_CHUNK = 1 << 20 };
    char *buf = malloc(REST_CHUNK);
    size_t got;
    while (buf && (got = fread(buf, 1, REST_CHUNK, f)) > 0)
        XXH3_64bits_update(hash, buf, got);
    free(buf);
    return buf && !ferror(f);
}

/* Opens path for a scan, unless the record already answers it: 0 (nothing to read) when it is
 * not a regular file (opening a FIFO would wait for a writer; the loader reports such inputs)
 * or its names were replayed from the record. *st is the opened file's, *hash a started XXH3
 * state when the digests want the file's hash (else NULL). */
static FILE *open_scan(ref_list *l, const char *path, const char *dir, int via, struct stat *st,
                       XXH3_state_t **hash)
{
    *hash = NULL;
    if (stat(path, st) != 0 || !S_ISREG(st->st_mode) || replay_names(l, st, dir, via))
        return NULL;
    FILE *f = fopen(path, "rb");
    if (f && l->digests && fstat(fileno(f), st) == 0 && (*hash = XXH3_createState()))
        XXH3_64bits_reset(*hash);
    return f;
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

int mb_reference_gltf_uri(const char *gltf_path, const char *uri, char out[PATH_MAX])
{
    char dir[PATH_MAX], name[PATH_MAX];
    if (!uri || has_uri_scheme(uri))
        return 0;
    mb_reference_dir(gltf_path, dir);
    percent_decode(uri, name);
    return *name && mb_reference_join(dir, name, out);
}

/* Adds the buffers[].uri and images[].uri of a glTF JSON document that name files. */
static void add_gltf_json_files(ref_list *l, json_t *root, const char *input)
{
    static const char *const arrays[] = {"buffers", "images"};
    char dir[PATH_MAX], name[PATH_MAX];
    mb_reference_dir(input, dir);
    for (size_t a = 0; a < sizeof arrays / sizeof arrays[0]; ++a) {
        json_t *items = json_object_get(root, arrays[a]), *item;
        size_t i;
        json_array_foreach(items, i, item) {
            const char *uri = json_string_value(json_object_get(item, "uri"));
            if (!uri || has_uri_scheme(uri))
                continue;
            percent_decode(uri, name);
            add_file(l, dir, name, -1);
        }
    }
}

/* Parses JSON text (a UTF-8 byte-order mark allowed, as tinygltf allows it). */
static mb_result parse_gltf_json(ref_list *l, const char *text, size_t size, const char *input, mb_error *err)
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

/* Reads size bytes of f (from where it is) into a new buffer, hashed into hash when given;
 * NULL on a short read or no memory. */
static char *read_bytes(FILE *f, size_t size, XXH3_state_t *hash)
{
    char *buf = malloc(size ? size : 1);
    if (!buf)
        return NULL;
    if (fread(buf, 1, size, f) != size) {
        free(buf);
        return NULL;
    }
    if (hash)
        XXH3_64bits_update(hash, buf, size);
    return buf;
}

static uint32_t le32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* A .gltf, or a GLB: 12-byte header ("glTF", version 2, length), then the JSON chunk (length,
 * "JSON"). The whole file is hashed on the way when the digests want it. */
static mb_result add_gltf_files(ref_list *l, const char *input, int glb, mb_error *err)
{
    char dir[PATH_MAX];
    mb_reference_dir(input, dir);
    struct stat st;
    XXH3_state_t *hash;
    FILE *f = open_scan(l, input, dir, -1, &st, &hash);
    if (!f)
        return MB_OK; /* nothing to read, or the loader reports an unreadable input */
    const size_t first = l->refs->count;
    mb_result r = MB_OK;
    char *json = NULL;
    size_t size = 0;
    unsigned char head[20];
    if (!glb) {
        size = (size_t)st.st_size;
        if (!(json = read_bytes(f, size, hash)))
            r = mb_error_set(err, MB_ERR_INPUT, "%s: cannot read the whole file", input);
    } else if (fread(head, 1, sizeof head, f) != sizeof head || memcmp(head, "glTF", 4) ||
               le32(head + 16) != 0x4E4F534Au) {
        r = mb_error_set(err, MB_ERR_INPUT, "%s: not a GLB with a JSON chunk; cannot list the files it references",
                         input);
    } else {
        if (hash)
            XXH3_64bits_update(hash, head, sizeof head);
        size = le32(head + 12);
        if (!(json = read_bytes(f, size, hash)))
            r = mb_error_set(err, MB_ERR_INPUT,
                             "%s: the JSON chunk (%lu bytes) is truncated; cannot list the files it references",
                             input, (unsigned long)size);
    }
    if (r == MB_OK)
        r = parse_gltf_json(l, json, size, input, err);
    if (r == MB_OK && hash && hash_rest(f, hash))
        record_names(l, first, &st, XXH3_64bits_digest(hash));
    XXH3_freeState(hash);
    free(json);
    fclose(f);
    return r;
}

/* ---------------------------------------------------------------- line-based formats */

typedef struct line_scan {
    ref_list *list;
    int via;
    char dir[PATH_MAX];
} line_scan;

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
 * needle occurs in them: fn must ignore every line without it. When the digests want hashes,
 * the whole file is hashed on the way (read to its end even when fn stopped early) and
 * recorded with the names it added; a file the record holds with its names is not read, its
 * names are added as they were. A file that cannot be opened adds nothing. */
static void for_each_line(ref_list *l, const char *path, line_fn fn, line_scan *s, const char *needle)
{
    struct stat st;
    XXH3_state_t *hash;
    FILE *f = open_scan(l, path, s->dir, s->via, &st, &hash);
    if (!f)
        return; /* nothing to read, or replayed */
    const size_t first = l->refs->count;
    char *buf = malloc(CHUNK_BYTES + LINE_KEEP);
    if (!buf) {
        l->out_of_memory = 1;
        XXH3_freeState(hash);
        fclose(f);
        return;
    }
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
            stop = fn(s, p, len < LINE_KEEP ? len : LINE_KEEP);
            if (!nl) {
                skipping = !eof;
                break;
            }
            p = nl + 1;
        }
        if (eof || stop)
            break;
    }
    if (hash && !ferror(f) && hash_rest(f, hash)) /* a PLY's scan stops at its header */
        record_names(l, first, &st, XXH3_64bits_digest(hash));
    XXH3_freeState(hash);
    free(buf);
    fclose(f);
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
static void add_name(ref_list *l, const char *dir, const char *b, const char *e, int via)
{
    char name[PATH_MAX];
    snprintf(name, sizeof name, "%.*s", (int)(e - b), b);
    add_file(l, dir, name, via);
    if (strchr(name, '\\')) {
        for (char *c = name; *c; ++c)
            if (*c == '\\')
                *c = '/';
        add_file(l, dir, name, via);
    }
}

/* Adds the file named by words [first, count): the rest of the line (names may hold spaces)
 * and, when that is several words, each word alone too, since both readings occur. */
static void add_named_files(ref_list *l, const char *dir, const words *w, int first, int via)
{
    if (first >= w->count)
        return;
    add_name(l, dir, w->begin[first], w->line_end, via);
    for (int i = first; w->count - first > 1 && i < w->count; ++i)
        add_name(l, dir, w->begin[i], w->end[i], via);
}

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
        add_named_files(s->list, s->dir, &w, 1, -1);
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
 * -mm (two) and -o/-s/-t (up to three numbers); an unknown option's numbers are skipped.
 * Returns the index of the file name's first word (0: not a texture statement) and, when map
 * is not NULL, fills in the options it knows. */
static int mtl_map_words(const words *w, mb_mtl_map *map)
{
    static const char *const statements[] = {"bump", "disp", "decal", "refl", "norm"};
    static const char *const one_value[] = {"-blendu", "-blendv", "-boost", "-cc", "-clamp",
                                            "-bm", "-texres", "-imfchan", "-type"};
    if (w->count < 2)
        return 0;
    int texture = w->end[0] - w->begin[0] > 4 && !strncasecmp(w->begin[0], "map_", 4);
    for (size_t i = 0; !texture && i < sizeof statements / sizeof statements[0]; ++i)
        texture = word_is(w, 0, statements[i]);
    if (!texture)
        return 0;
    int i = 1;
    while (i < w->count - 1 && w->begin[i][0] == '-') {
        const int option = i;
        int values = word_is(w, i, "-mm") ? 2 : 0, numbers = 0;
        for (size_t k = 0; k < sizeof one_value / sizeof one_value[0]; ++k)
            values = word_is(w, i, one_value[k]) ? 1 : values;
        if (!values)
            numbers = word_is(w, i, "-o") || word_is(w, i, "-s") || word_is(w, i, "-t") ? 3 : 64;
        ++i;
        if (map && values == 1 && i < w->count - 1) {
            if (word_is(w, option, "-clamp"))
                map->clamp = word_is(w, i, "on");
            if (word_is(w, option, "-imfchan"))
                map->channel = word_is(w, i, "g") ? 1 : word_is(w, i, "b") ? 2 : 0;
            if (word_is(w, option, "-bm") && is_number(w->begin[i], w->end[i]))
                map->bump_multiplier = strtod(w->begin[i], NULL);
        }
        double *xyz = !map ? NULL : word_is(w, option, "-o") ? map->offset : word_is(w, option, "-s") ? map->scale : NULL;
        for (; values > 0 && i < w->count - 1; --values)
            ++i;
        for (int k = 0; numbers > 0 && i < w->count - 1 && is_number(w->begin[i], w->end[i]); --numbers, ++k, ++i)
            if (xyz && k < 3)
                xyz[k] = strtod(w->begin[i], NULL);
    }
    return i;
}

int mb_mtl_map_parse(const char *line, size_t len, mb_mtl_map *map)
{
    words w;
    split_words(line, len, &w);
    *map = (mb_mtl_map){.scale = {1, 1, 1}, .bump_multiplier = 1};
    const int first = mtl_map_words(&w, map);
    if (!first)
        return 0;
    snprintf(map->statement, sizeof map->statement, "%.*s", (int)(w.end[0] - w.begin[0]), w.begin[0]);
    snprintf(map->name, sizeof map->name, "%.*s", (int)(w.line_end - w.begin[first]), w.begin[first]);
    return 1;
}

static int mtl_line(void *user, const char *line, size_t len)
{
    line_scan *s = user;
    words w;
    split_words(line, len, &w);
    const int first = mtl_map_words(&w, NULL);
    if (first)
        add_named_files(s->list, s->dir, &w, first, s->via);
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
        add_named_files(s->list, s->dir, &w, 2, -1);
    return 0;
}

static void add_obj_files(ref_list *l, const char *input)
{
    line_scan s = {l, -1, {0}};
    mb_reference_dir(input, s.dir);
    size_t first = l->refs->count;
    for_each_line(l, input, obj_line, &s, "mtllib");
    /* The .mtl files just added, each scanned for its texture maps. A map is relative to the
     * .mtl as the OBJ names it (not to a symlink's target). */
    size_t last = l->refs->count;
    for (size_t i = first; i < last; ++i) {
        line_scan m = {l, (int)i, {0}};
        mb_reference_dir(l->refs->items[i].path, m.dir);
        for_each_line(l, l->refs->items[i].path, mtl_line, &m, NULL);
    }
}

/* A part folder's files (mesh_format.h), each followed by the files it references. A folder
 * that cannot be listed lists nothing: its loader says why. */
static mb_result add_folder_files(ref_list *l, const char *dir, mb_error *err)
{
    char **paths = NULL;
    size_t n = 0;
    if (mb_mesh_folder_files(dir, &paths, &n, NULL) != MB_OK)
        return MB_OK;
    mb_result r = MB_OK;
    for (size_t i = 0; i < n && r == MB_OK && !l->out_of_memory; ++i) {
        const int via = (int)l->refs->count;
        const char *slash = strrchr(paths[i], '/');
        add_file(l, dir, slash ? slash + 1 : paths[i], -1);
        mb_mesh_references own = {0};
        r = mb_mesh_references_list(paths[i], l->digests, &own, err);
        const int base = (int)l->refs->count;
        for (size_t k = 0; r == MB_OK && k < own.count; ++k) {
            /* The name stays as its file writes it; the path is already joined to that file's folder. */
            const int before = (int)l->refs->count;
            add_file(l, NULL, own.items[k].path, own.items[k].via < 0 ? via : base + own.items[k].via);
            if ((int)l->refs->count > before) {
                free(l->refs->items[before].name);
                if (!(l->refs->items[before].name = strdup(own.items[k].name)))
                    l->out_of_memory = 1;
            }
        }
        mb_mesh_references_free(&own);
    }
    mb_mesh_folder_files_free(paths, n);
    return r;
}

mb_result mb_mesh_references_list(const char *path, mb_file_digests *digests, mb_mesh_references *refs,
                                  mb_error *err)
{
    ref_list l = {refs, 0, digests};
    mb_result r = MB_OK;
    struct stat st;
    if (stat(path, &st) == 0 && S_ISDIR(st.st_mode))
        r = add_folder_files(&l, path, err);
    else if (has_ext(path, ".gltf") || has_ext(path, ".glb"))
        r = add_gltf_files(&l, path, has_ext(path, ".glb"), err);
    else if (has_ext(path, ".obj"))
        add_obj_files(&l, path);
    else if (has_ext(path, ".ply")) {
        line_scan s = {&l, -1, {0}};
        mb_reference_dir(path, s.dir);
        for_each_line(&l, path, ply_header_line, &s, NULL);
    }
    if (r == MB_OK && l.out_of_memory)
        r = mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory listing the files it references", path);
    return r;
}
