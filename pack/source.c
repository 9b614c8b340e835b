/* source.c - channel source expressions: the parser (recursive descent over the grammar in
 * maskbake.h) and the row evaluator. Both constant folding and evaluation go through one
 * per-operation row kernel, so a folded constant is the value the evaluator would compute. */
#define _POSIX_C_SOURCE 200809L
#include "maskbake.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Limits that keep a hostile source from exhausting the stack or memory. */
#define MB_SOURCE_MAX_TEXT 65536
#define MB_SOURCE_MAX_DEPTH 64

static const struct {
    const char *name;
    mb_source_op op;
    int sources; /* leading arguments that are sources */
    int params;  /* trailing arguments that are plain numbers */
    const char *signature;
} functions[] = {
    {"invert", MB_SRC_INVERT, 1, 0, "invert(x)"},
    {"remap", MB_SRC_REMAP, 1, 2, "remap(x, lo, hi)"},
    {"smoothstep", MB_SRC_SMOOTHSTEP, 1, 2, "smoothstep(x, a, b)"},
    {"gamma", MB_SRC_GAMMA, 1, 1, "gamma(x, g)"},
    {"min", MB_SRC_MIN, 2, 0, "min(a, b)"},
    {"max", MB_SRC_MAX, 2, 0, "max(a, b)"},
    {"mul", MB_SRC_MUL, 2, 0, "mul(a, b)"},
};
#define FUNCTION_COUNT (sizeof functions / sizeof functions[0])

/* Extensions that make a bare word an image path (what OIIO reads that a map is stored in). */
static const char *const image_extensions[] = {"png", "exr", "tif", "tiff", "tga", "jpg", "jpeg", "bmp",
                                               "hdr", "webp", "psd", "dds", "dpx", "ppm", "pgm", "pnm",
                                               "sgi", "rgb", "iff", "gif", "jp2", "heic", "avif", "tx"};

/* ---------------------------------------------------------------- the row kernel */

static float clamp_unit(float v)
{
    return v > 0.0f ? (v < 1.0f ? v : 1.0f) : 0.0f; /* NaN -> 0 */
}

/* out[x] = op(a[x], b[x]) for x < w; a and b are the operand rows (b unused by unary ops). */
static void apply_row(const mb_source_node *n, const float *a, const float *b, float *out, int w)
{
    switch (n->op) {
    case MB_SRC_INVERT:
        for (int x = 0; x < w; ++x)
            out[x] = 1.0f - a[x];
        break;
    case MB_SRC_REMAP: {
        const float lo = n->params[0], scale = 1.0f / (n->params[1] - n->params[0]);
        for (int x = 0; x < w; ++x)
            out[x] = clamp_unit((a[x] - lo) * scale);
        break;
    }
    case MB_SRC_SMOOTHSTEP: {
        const float lo = n->params[0], scale = 1.0f / (n->params[1] - n->params[0]);
        for (int x = 0; x < w; ++x) {
            const float t = clamp_unit((a[x] - lo) * scale);
            out[x] = t * t * (3.0f - 2.0f * t);
        }
        break;
    }
    case MB_SRC_GAMMA:
        for (int x = 0; x < w; ++x)
            out[x] = a[x] > 0.0f ? powf(a[x], n->params[0]) : 0.0f;
        break;
    case MB_SRC_MIN:
        for (int x = 0; x < w; ++x)
            out[x] = a[x] < b[x] ? a[x] : b[x];
        break;
    case MB_SRC_MAX:
        for (int x = 0; x < w; ++x)
            out[x] = a[x] > b[x] ? a[x] : b[x];
        break;
    case MB_SRC_MUL:
        for (int x = 0; x < w; ++x)
            out[x] = a[x] * b[x];
        break;
    case MB_SRC_CONSTANT:
    case MB_SRC_SIGNAL:
    case MB_SRC_IMAGE:
        break; /* leaves are read by the evaluator, never applied */
    }
}

static int arg_count(mb_source_op op)
{
    return op == MB_SRC_MIN || op == MB_SRC_MAX || op == MB_SRC_MUL ? 2
           : op >= MB_SRC_INVERT                                   ? 1
                                                                   : 0;
}

/* ---------------------------------------------------------------- building expressions */

void mb_source_free(mb_source_expr *e)
{
    if (!e)
        return;
    for (int i = 0; i < e->image_count; ++i)
        free(e->images[i].path);
    free(e->images);
    free(e->nodes);
    free(e->text);
    memset(e, 0, sizeof *e);
}

/* Appends a node; returns its index or -1 when out of memory. */
static int push_node(mb_source_expr *e, const mb_source_node *n)
{
    mb_source_node *grown = realloc(e->nodes, (size_t)(e->node_count + 1) * sizeof *grown);
    if (!grown)
        return -1;
    e->nodes = grown;
    e->nodes[e->node_count] = *n;
    return e->node_count++;
}

/* The index of (path, channel) in e->images, added when new; -1 when out of memory. */
static int intern_image(mb_source_expr *e, const char *path, size_t path_len, int channel)
{
    for (int i = 0; i < e->image_count; ++i)
        if (e->images[i].channel == channel && strlen(e->images[i].path) == path_len &&
            !memcmp(e->images[i].path, path, path_len))
            return i;
    mb_source_image *grown = realloc(e->images, (size_t)(e->image_count + 1) * sizeof *grown);
    if (!grown)
        return -1;
    e->images = grown;
    char *copy = malloc(path_len + 1);
    if (!copy)
        return -1;
    memcpy(copy, path, path_len);
    copy[path_len] = 0;
    e->images[e->image_count].path = copy;
    e->images[e->image_count].channel = channel;
    return e->image_count++;
}

/* Adds an operation node over operand nodes; when every operand is a constant node at the end
 * of the list, they are replaced by one constant (folded through the row kernel). */
static int push_op(mb_source_expr *e, mb_source_op op, const int *args, const float *params)
{
    mb_source_node n;
    memset(&n, 0, sizeof n);
    n.op = op;
    const int count = arg_count(op);
    int all_constant = 1;
    for (int i = 0; i < count; ++i) {
        n.args[i] = args[i];
        all_constant &= e->nodes[args[i]].op == MB_SRC_CONSTANT;
    }
    if (params)
        memcpy(n.params, params, sizeof n.params);
    if (!all_constant)
        return push_node(e, &n);
    float a = e->nodes[args[0]].value, b = count > 1 ? e->nodes[args[1]].value : 0.0f, v;
    apply_row(&n, &a, &b, &v, 1);
    /* Constant operands were each pushed last, so they are the list's tail. */
    e->node_count -= count;
    mb_source_node c;
    memset(&c, 0, sizeof c);
    c.op = MB_SRC_CONSTANT;
    c.value = clamp_unit(v);
    return push_node(e, &c);
}

mb_result mb_source_from_constant(float value, mb_source_expr *out, mb_error *err)
{
    memset(out, 0, sizeof *out);
    if (!(value >= 0.0f && value <= 1.0f))
        return mb_error_set(err, MB_ERR_USAGE, "constant %g is outside [0, 1]", (double)value);
    char text[32];
    snprintf(text, sizeof text, "%.9g", (double)value);
    mb_source_node n;
    memset(&n, 0, sizeof n);
    n.op = MB_SRC_CONSTANT;
    n.value = value;
    if (!(out->text = strdup(text)) || push_node(out, &n) < 0) {
        mb_source_free(out);
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory for a source");
    }
    return MB_OK;
}

mb_result mb_source_from_signal(mb_signal signal, mb_source_expr *out, mb_error *err)
{
    memset(out, 0, sizeof *out);
    if ((unsigned)signal >= MB_SIG_COUNT)
        return mb_error_set(err, MB_ERR_USAGE, "signal %d does not exist", (int)signal);
    mb_source_node n;
    memset(&n, 0, sizeof n);
    n.op = MB_SRC_SIGNAL;
    n.signal = signal;
    out->signals = MB_SIGNAL_BIT(signal);
    if (!(out->text = strdup(mb_signal_name(signal))) || push_node(out, &n) < 0) {
        mb_source_free(out);
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory for a source");
    }
    return MB_OK;
}

mb_result mb_source_from_image(const char *path, int channel, mb_source_expr *out, mb_error *err)
{
    memset(out, 0, sizeof *out);
    if (!path || !*path)
        return mb_error_set(err, MB_ERR_USAGE, "empty image path");
    if (channel < -1 || channel > 3)
        return mb_error_set(err, MB_ERR_USAGE, "%s: channel %d does not exist", path, channel);
    size_t len = strlen(path);
    out->text = malloc(len + 3);
    mb_source_node n;
    memset(&n, 0, sizeof n);
    n.op = MB_SRC_IMAGE;
    if (!out->text || (n.image = intern_image(out, path, len, channel)) < 0 || push_node(out, &n) < 0) {
        mb_source_free(out);
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory for a source");
    }
    memcpy(out->text, path, len + 1);
    if (channel >= 0) {
        out->text[len] = ':';
        out->text[len + 1] = "rgba"[channel];
        out->text[len + 2] = 0;
    }
    return MB_OK;
}

mb_result mb_source_copy(const mb_source_expr *src, mb_source_expr *dst, mb_error *err)
{
    memset(dst, 0, sizeof *dst);
    dst->signals = src->signals;
    int ok = (dst->text = strdup(src->text ? src->text : "")) != NULL;
    if (ok && src->node_count) {
        dst->nodes = malloc((size_t)src->node_count * sizeof *dst->nodes);
        ok = dst->nodes != NULL;
        if (ok) {
            memcpy(dst->nodes, src->nodes, (size_t)src->node_count * sizeof *dst->nodes);
            dst->node_count = src->node_count;
        }
    }
    for (int i = 0; ok && i < src->image_count; ++i)
        ok = intern_image(dst, src->images[i].path, strlen(src->images[i].path), src->images[i].channel) == i;
    if (!ok) {
        mb_source_free(dst);
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory copying a source");
    }
    return MB_OK;
}

mb_result mb_source_invert(mb_source_expr *e, mb_error *err)
{
    if (!e->node_count)
        return mb_error_set(err, MB_ERR_USAGE, "invert: empty source");
    const char *old = e->text ? e->text : "";
    char *text = malloc(strlen(old) + sizeof "invert()");
    int root = e->node_count - 1;
    if (!text || push_op(e, MB_SRC_INVERT, &root, NULL) < 0) {
        free(text);
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory for a source");
    }
    sprintf(text, "invert(%s)", old);
    free(e->text);
    e->text = text;
    return MB_OK;
}

int mb_source_is_constant(const mb_source_expr *e, float *value)
{
    if (!e || e->node_count != 1 || e->nodes[0].op != MB_SRC_CONSTANT)
        return 0;
    if (value)
        *value = e->nodes[0].value;
    return 1;
}

/* ---------------------------------------------------------------- the parser */

typedef struct parser {
    const char *text;
    size_t len;
    size_t pos;
    size_t first, last;  /* the text's non-blank span, to tell a whole-text token from a part */
    const mb_source_parse_options *opts;
    mb_source_expr *e;
    int depth;
    mb_result result;    /* MB_OK until the first error */
    int column;
    mb_error *err;
} parser;

/* Records the first error: the problem, and where it is unless the token is the whole text. */
#if defined(__GNUC__)
__attribute__((format(printf, 4, 5)))
#endif
static int fail(parser *p, size_t at, size_t token_len, const char *fmt, ...)
{
    if (p->result != MB_OK)
        return -1;
    char what[768];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    p->result = MB_ERR_USAGE;
    p->column = (int)at + 1;
    if (at <= p->first && at + token_len >= p->last)
        mb_error_set(p->err, MB_ERR_USAGE, "%s", what);
    else
        mb_error_set(p->err, MB_ERR_USAGE, "%s at column %d of '%.200s'", what, p->column, p->text);
    return -1;
}

static int oom(parser *p)
{
    if (p->result == MB_OK) {
        p->result = MB_ERR_NOMEM;
        mb_error_set(p->err, MB_ERR_NOMEM, "out of memory parsing a source");
    }
    return -1;
}

static void skip_blank(parser *p)
{
    while (p->pos < p->len && isspace((unsigned char)p->text[p->pos]))
        ++p->pos;
}

static int is_delimiter(char c)
{
    return c == ',' || c == '(' || c == ')' || c == '\'' || c == '"' || isspace((unsigned char)c);
}

static int span_equals(const char *s, size_t n, const char *word)
{
    return strlen(word) == n && !memcmp(s, word, n);
}

static int looks_like_image(const char *s, size_t n)
{
    if (memchr(s, '/', n) || memchr(s, '\\', n))
        return 1;
    const char *dot = NULL;
    for (size_t i = 0; i < n; ++i)
        if (s[i] == '.')
            dot = s + i;
    if (!dot)
        return 0;
    const char *ext = dot + 1;
    const size_t ext_len = n - (size_t)(ext - s);
    for (size_t i = 0; i < sizeof image_extensions / sizeof image_extensions[0]; ++i) {
        const char *x = image_extensions[i];
        if (strlen(x) != ext_len)
            continue;
        size_t k = 0;
        while (k < ext_len && tolower((unsigned char)ext[k]) == x[k])
            ++k;
        if (k == ext_len)
            return 1;
    }
    return 0;
}

/* The modifier ":word" names: 0..3 a channel, 4 invert, -1 none. */
static int modifier_of(const char *s, size_t n)
{
    static const char *const words[] = {"r", "g", "b", "a", "invert"};
    for (int i = 0; i < 5; ++i)
        if (span_equals(s, n, words[i]))
            return i;
    return -1;
}

/* Peels ":r|g|b|a" and ":invert" off the end of [b, *e); a colon at b stays part of the word. */
static int peel_modifiers(parser *p, size_t b, size_t *e, int *channel, int *invert)
{
    *channel = -1;
    *invert = 0;
    for (;;) {
        size_t colon = *e;
        while (colon > b && p->text[colon - 1] != ':')
            --colon;
        if (colon <= b + 1) /* no colon, or only one at the very start */
            return 0;
        --colon;
        int m = modifier_of(p->text + colon + 1, *e - colon - 1);
        if (m < 0)
            return 0;
        if (m == 4) {
            if (*invert)
                return fail(p, colon, *e - colon, "':invert' given twice");
            *invert = 1;
        } else {
            if (*channel >= 0)
                return fail(p, colon, *e - colon, "more than one channel selected (':%c' and ':%c')",
                            "rgba"[m], "rgba"[*channel]);
            *channel = m;
        }
        *e = colon;
    }
}

static const char *const *signal_names(size_t *count)
{
    static const char *names[MB_SIG_COUNT];
    for (int s = 0; s < MB_SIG_COUNT; ++s)
        names[s] = mb_signal_name((mb_signal)s);
    *count = MB_SIG_COUNT;
    return names;
}

/* Adds an image node for path [b, e) (resolved against base_dir when relative). */
static int push_image(parser *p, const char *path, size_t n, int channel)
{
    const char *dir = p->opts ? p->opts->base_dir : NULL;
    int idx;
    if (dir && *dir && path[0] != '/') {
        size_t dn = strlen(dir);
        char *joined = malloc(dn + n + 2);
        if (!joined)
            return oom(p);
        memcpy(joined, dir, dn);
        size_t at = dn;
        if (dn && dir[dn - 1] != '/')
            joined[at++] = '/';
        memcpy(joined + at, path, n);
        idx = intern_image(p->e, joined, at + n, channel);
        free(joined);
    } else {
        idx = intern_image(p->e, path, n, channel);
    }
    if (idx < 0)
        return oom(p);
    mb_source_node node;
    memset(&node, 0, sizeof node);
    node.op = MB_SRC_IMAGE;
    node.image = idx;
    int i = push_node(p->e, &node);
    return i < 0 ? oom(p) : i;
}

/* A constant or signal named by word (NUL-terminated [b, e) of the text), or -1 with no error
 * recorded when the word is neither. */
static int constant_or_signal(parser *p, const char *word, size_t b, size_t e, int channel)
{
    mb_source_node node;
    memset(&node, 0, sizeof node);
    const char c = word[0];
    if (isdigit((unsigned char)c) || c == '.' || c == '-' || c == '+') {
        char *end = NULL;
        errno = 0;
        double v = strtod(word, &end);
        if (end != word && !*end) {
            if (errno || !isfinite(v) || v < 0.0 || v > 1.0)
                return fail(p, b, e - b, "constant %s is outside [0, 1]", word);
            if (channel >= 0)
                return fail(p, b, e - b, "':%c' selects an image channel, but %s is a constant",
                            "rgba"[channel], word);
            node.op = MB_SRC_CONSTANT;
            node.value = (float)v;
            int i = push_node(p->e, &node);
            return i < 0 ? oom(p) : i;
        }
    }
    mb_signal sig = mb_signal_from_name(word);
    if (sig == MB_SIG_COUNT)
        return -1;
    if (p->opts && p->opts->no_signals)
        return fail(p, b, e - b,
                    "'%s' is a baked signal, and pack reads constants and images only (write ./%s for a "
                    "file of that name)", word, word);
    if (channel >= 0)
        return fail(p, b, e - b, "':%c' selects an image channel, but '%s' is a signal", "rgba"[channel], word);
    if (sig == MB_SIG_NORMAL_VARIANCE && p->opts && p->opts->smoothness)
        sig = MB_SIG_FILTERED_SMOOTHNESS;
    node.op = MB_SRC_SIGNAL;
    node.signal = sig;
    p->e->signals |= MB_SIGNAL_BIT(sig);
    int i = push_node(p->e, &node);
    return i < 0 ? oom(p) : i;
}

/* The error for a bare word that is no constant, signal or image path. */
static int unknown_word(parser *p, const char *s, size_t n, size_t b)
{
    char word[128];
    snprintf(word, sizeof word, "%.*s", (int)(n < 127 ? n : 127), s);
    if (p->opts && p->opts->no_signals)
        return fail(p, b, n,
                    "'%s' is neither a constant in [0, 1] nor an image path (write ./%s for a file without "
                    "an extension)", word, word);
    size_t count;
    const char *const *names = signal_names(&count);
    const char *near = n < 127 ? mb_closest_name(word, names, count) : NULL;
    if (near)
        return fail(p, b, n, "unknown signal '%s' (did you mean '%s'?)", word, near);
    return fail(p, b, n,
                "unknown source '%s': not a constant in [0, 1], a signal (ao, curvature, cavity, "
                "normal-variance, vertex-color.r|g|b|a, material.metallic|roughness|base-color.r|g|b, "
                "low-material.metallic|roughness, normal.x|y|z) or an image path (write ./%s for a file "
                "without an extension)", word, word);
}

/* Wraps node idx in invert() when asked. */
static int maybe_invert(parser *p, int idx, int invert)
{
    if (idx < 0 || !invert)
        return idx;
    idx = push_op(p->e, MB_SRC_INVERT, &idx, NULL);
    return idx < 0 ? oom(p) : idx;
}

/* A bare primary: the text [b, e), modifiers included. */
static int word_primary(parser *p, size_t b, size_t e)
{
    int channel, invert;
    size_t base_e = e;
    if (peel_modifiers(p, b, &base_e, &channel, &invert) < 0)
        return -1;
    const char *s = p->text + b;
    const size_t n = base_e - b;
    int idx = -1;
    if (n < 128) {
        char word[128];
        memcpy(word, s, n);
        word[n] = 0;
        idx = constant_or_signal(p, word, b, base_e, channel);
        if (p->result != MB_OK)
            return -1;
    }
    if (idx < 0) {
        if (!looks_like_image(s, n))
            return unknown_word(p, s, n, b);
        idx = push_image(p, s, n, channel);
    }
    return maybe_invert(p, idx, invert);
}

/* A quoted path [path_b, path_e) (the quotes at path_b - 1 and path_e), modifiers up to e. */
static int quoted_primary(parser *p, size_t path_b, size_t path_e, size_t e)
{
    int channel, invert;
    size_t base_e = e;
    if (peel_modifiers(p, path_e, &base_e, &channel, &invert) < 0)
        return -1;
    if (base_e != path_e + 1)
        return fail(p, path_e + 1, e - path_e - 1, "unexpected '%.*s' after the quoted path (only :r :g :b :a "
                    ":invert may follow it)", (int)(base_e - path_e - 1), p->text + path_e + 1);
    if (path_e == path_b)
        return fail(p, path_b - 1, 2, "empty image path");
    return maybe_invert(p, push_image(p, p->text + path_b, path_e - path_b, channel), invert);
}

/* A plain number argument (remap's lo, hi, ...): any finite value. */
static int number_arg(parser *p, const char *fn, const char *what, float *out)
{
    skip_blank(p);
    size_t b = p->pos;
    while (p->pos < p->len && !is_delimiter(p->text[p->pos]))
        ++p->pos;
    char word[64];
    size_t n = p->pos - b;
    if (n == 0 || n >= sizeof word)
        return fail(p, b, n, "%s: %s must be a number", fn, what);
    memcpy(word, p->text + b, n);
    word[n] = 0;
    char *end = NULL;
    errno = 0;
    double v = strtod(word, &end);
    if (end == word || *end || errno || !isfinite(v) || fabs(v) > 1e30)
        return fail(p, b, n, "%s: %s must be a number, not '%s'", fn, what, word);
    *out = (float)v;
    return 0;
}

static int expression(parser *p, int top);

static int call(parser *p, size_t name_b, size_t name_e)
{
    const char *name = p->text + name_b;
    const size_t n = name_e - name_b;
    size_t f = 0;
    while (f < FUNCTION_COUNT && !span_equals(name, n, functions[f].name))
        ++f;
    if (f == FUNCTION_COUNT) {
        const char *names[FUNCTION_COUNT];
        for (size_t i = 0; i < FUNCTION_COUNT; ++i)
            names[i] = functions[i].name;
        char word[64];
        snprintf(word, sizeof word, "%.*s", (int)(n < 63 ? n : 63), name);
        const char *near = mb_closest_name(word, names, FUNCTION_COUNT);
        if (near)
            return fail(p, name_b, n, "unknown function '%s' (did you mean '%s'?)", word, near);
        return fail(p, name_b, n,
                    "unknown function '%s' (invert, remap, smoothstep, gamma, min, max, mul)", word);
    }
    if (++p->depth > MB_SOURCE_MAX_DEPTH)
        return fail(p, name_b, n, "functions nested more than %d deep", MB_SOURCE_MAX_DEPTH);
    const char *fn = functions[f].name;
    static const char *const param_names[][2] = {
        [MB_SRC_REMAP] = {"lo", "hi"}, [MB_SRC_SMOOTHSTEP] = {"a", "b"}, [MB_SRC_GAMMA] = {"g", ""}};
    int args[2] = {0, 0};
    float params[2] = {0, 0};
    const int total = functions[f].sources + functions[f].params;
    for (int i = 0; i < total; ++i) {
        skip_blank(p);
        if (i > 0) {
            if (p->pos >= p->len || p->text[p->pos] != ',')
                return fail(p, p->pos, 1, "%s takes %d arguments: %s", fn, total, functions[f].signature);
            ++p->pos;
        }
        if (i < functions[f].sources) {
            if ((args[i] = expression(p, 0)) < 0)
                return -1;
        } else if (number_arg(p, fn, param_names[functions[f].op][i - functions[f].sources],
                              &params[i - functions[f].sources]) < 0) {
            return -1;
        }
    }
    skip_blank(p);
    if (p->pos >= p->len || p->text[p->pos] != ')') {
        if (p->pos < p->len && p->text[p->pos] == ',')
            return fail(p, p->pos, 1, "%s takes %d argument%s: %s", fn, total, total == 1 ? "" : "s",
                        functions[f].signature);
        return fail(p, p->pos, 1, "expected ')' to close %s(", fn);
    }
    ++p->pos;
    mb_source_op op = functions[f].op;
    if ((op == MB_SRC_REMAP || op == MB_SRC_SMOOTHSTEP) && params[0] == params[1])
        return fail(p, name_b, p->pos - name_b, "%s: %s and %s must differ", fn, param_names[op][0],
                    param_names[op][1]);
    if (op == MB_SRC_GAMMA && !(params[0] > 0.0f))
        return fail(p, name_b, p->pos - name_b, "gamma: g must be > 0");
    --p->depth;
    int idx = push_op(p->e, op, args, params);
    return idx < 0 ? oom(p) : idx;
}

static int quoted(parser *p, int top)
{
    const char q = p->text[p->pos];
    const size_t b = p->pos;
    const char *close = memchr(p->text + b + 1, q, p->len - b - 1);
    if (!close)
        return fail(p, b, p->len - b, "unterminated quote %c", q);
    const size_t path_e = (size_t)(close - p->text);
    size_t e = path_e + 1;
    if (top) {
        e = p->len;
        while (e > path_e + 1 && isspace((unsigned char)p->text[e - 1]))
            --e;
    } else {
        while (e < p->len && !is_delimiter(p->text[e]))
            ++e;
    }
    p->pos = e;
    return quoted_primary(p, b + 1, path_e, e);
}

static int expression(parser *p, int top)
{
    skip_blank(p);
    if (p->pos >= p->len)
        return fail(p, p->pos, 0, top ? "empty source (give a constant in [0, 1], a signal, an image path "
                                        "or a function such as invert(x))"
                                      : "expected a source");
    const size_t b = p->pos;
    const char c = p->text[b];
    if (isalpha((unsigned char)c) || c == '_') {
        size_t e = b;
        while (e < p->len && (isalnum((unsigned char)p->text[e]) || p->text[e] == '_'))
            ++e;
        size_t k = e;
        while (k < p->len && isspace((unsigned char)p->text[k]))
            ++k;
        if (k < p->len && p->text[k] == '(') {
            p->pos = k + 1;
            return call(p, b, e);
        }
    }
    if (c == '\'' || c == '"')
        return quoted(p, top);
    size_t e = b;
    if (top) {
        e = p->len;
        while (e > b && isspace((unsigned char)p->text[e - 1]))
            --e;
    } else {
        while (e < p->len && !is_delimiter(p->text[e]))
            ++e;
    }
    if (e == b)
        return fail(p, b, 1, "expected a source, not '%c'", c);
    p->pos = e;
    return word_primary(p, b, e);
}

mb_result mb_source_parse(const char *text, const mb_source_parse_options *opts, mb_source_expr *out,
                          int *column, mb_error *err)
{
    memset(out, 0, sizeof *out);
    if (column)
        *column = 0;
    if (!text)
        return mb_error_set(err, MB_ERR_USAGE, "no source given");
    const size_t len = strlen(text);
    if (len > MB_SOURCE_MAX_TEXT)
        return mb_error_set(err, MB_ERR_USAGE, "source of %zu bytes is too long (at most %d)", len,
                            MB_SOURCE_MAX_TEXT);
    parser p;
    memset(&p, 0, sizeof p);
    p.text = text;
    p.len = len;
    p.opts = opts;
    p.e = out;
    p.err = err;
    p.first = 0;
    while (p.first < len && isspace((unsigned char)text[p.first]))
        ++p.first;
    p.last = len;
    while (p.last > p.first && isspace((unsigned char)text[p.last - 1]))
        --p.last;
    if (!(out->text = strdup(text)))
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory parsing a source");
    if (expression(&p, 1) >= 0) {
        skip_blank(&p);
        if (p.pos < len)
            fail(&p, p.pos, len - p.pos, "unexpected '%.40s' after the source", text + p.pos);
    }
    if (p.result != MB_OK) {
        if (column)
            *column = p.column;
        mb_source_free(out);
        return p.result;
    }
    return MB_OK;
}

/* ---------------------------------------------------------------- evaluation */

static const float *find_plane(const mb_source_image_set *set, const mb_source_image *im)
{
    for (int i = 0; set && i < set->plane_count; ++i)
        if (set->planes[i].channel == im->channel && !strcmp(set->planes[i].path, im->path))
            return set->planes[i].plane;
    return NULL;
}

mb_result mb_source_check_inputs(const mb_source_expr *e, const mb_source_inputs *in, mb_error *err)
{
    for (int s = 0; s < MB_SIG_COUNT; ++s)
        if ((e->signals & MB_SIGNAL_BIT(s)) && !in->signals[s])
            return mb_error_set(err, MB_ERR_USAGE, "source '%s' reads the signal '%s', which was not baked",
                                e->text ? e->text : "", mb_signal_name((mb_signal)s));
    for (int i = 0; i < e->image_count; ++i) {
        if (!in->images || in->images->width != in->width || in->images->height != in->height ||
            !find_plane(in->images, &e->images[i]))
            return mb_error_set(err, MB_ERR_INPUT, "%s: image not decoded at %d x %d", e->images[i].path,
                                in->width, in->height);
    }
    return MB_OK;
}

size_t mb_source_scratch_floats(const mb_source_expr *e, int width)
{
    return (size_t)(e->node_count > 0 ? e->node_count : 1) * (size_t)(width > 0 ? width : 1);
}

void mb_source_eval_row(const mb_source_expr *e, const mb_source_inputs *in, int y, float *row,
                        float *scratch)
{
    const int w = in->width;
    const size_t offset = (size_t)y * (size_t)w;
    for (int i = 0; i < e->node_count; ++i) {
        const mb_source_node *n = &e->nodes[i];
        float *out = scratch + (size_t)i * (size_t)w;
        const float *plane = NULL;
        float fill = 0.0f;
        switch (n->op) {
        case MB_SRC_CONSTANT:
            fill = n->value;
            break;
        case MB_SRC_SIGNAL:
            plane = (unsigned)n->signal < MB_SIG_COUNT ? in->signals[n->signal] : NULL;
            fill = mb_signal_neutral(n->signal);
            break;
        case MB_SRC_IMAGE:
            plane = find_plane(in->images, &e->images[n->image]);
            break;
        default:
            apply_row(n, scratch + (size_t)n->args[0] * (size_t)w, scratch + (size_t)n->args[1] * (size_t)w,
                      out, w);
            continue;
        }
        if (plane)
            memcpy(out, plane + offset, (size_t)w * sizeof *out);
        else
            for (int x = 0; x < w; ++x)
                out[x] = fill;
    }
    const float *root = scratch + (size_t)(e->node_count - 1) * (size_t)w;
    if (e->node_count == 0)
        memset(row, 0, (size_t)w * sizeof *row);
    else
        for (int x = 0; x < w; ++x)
            row[x] = clamp_unit(root[x]);
}

mb_result mb_source_eval_plane(const mb_source_expr *e, const mb_source_inputs *in, float *plane,
                               mb_error *err)
{
    if (in->width <= 0 || in->height <= 0)
        return mb_error_set(err, MB_ERR_USAGE, "source '%s': invalid size %d x %d", e->text ? e->text : "",
                            in->width, in->height);
    mb_result r = mb_source_check_inputs(e, in, err);
    if (r != MB_OK)
        return r;
    float *scratch = malloc(mb_source_scratch_floats(e, in->width) * sizeof *scratch);
    if (!scratch)
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory evaluating '%s'", e->text ? e->text : "");
    for (int y = 0; y < in->height; ++y)
        mb_source_eval_row(e, in, y, plane + (size_t)y * (size_t)in->width, scratch);
    free(scratch);
    return MB_OK;
}
