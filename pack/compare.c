/* compare.c - regression checks of two images or two output folders (maskbake/compare.h):
 * pairs the files, compares each pair with mb_image_compare, judges it against the limits and
 * writes the difference images. `maskbake compare` and `maskbake batch --golden` are this. */
#define _XOPEN_SOURCE 700
#include "maskbake/compare.h"
#include "maskbake/output.h"

#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

const char *mb_compare_status_name(mb_compare_status s)
{
    static const char *const names[] = {"pass", "fail", "missing_in_a", "missing_in_b", "error"};
    return s < MB_COMPARE_STATUS_COUNT ? names[s] : "error";
}

const char *mb_compare_channel_name(int c, int channels, char buf[16])
{
    static const char *const rgba[] = {"R", "G", "B", "A"};
    if (channels == 1)
        return "Y";
    if (channels == 2)
        return c == 0 ? "Y" : "A";
    if (c < 4)
        return rgba[c];
    snprintf(buf, 16, "%d", c);
    return buf;
}

/* strerror into the caller's buffer: strerror itself may share one buffer between threads. */
static const char *error_text(int e, char buf[128])
{
    if (strerror_r(e, buf, 128) != 0)
        snprintf(buf, 128, "error %d", e);
    return buf;
}

/* Bit k of the given limits, in the order max_rmse, max_abs, psnr_min, max_bias. */
static int limit_given(const mb_compare_limits *l, int k)
{
    const int given[4] = {l->has_max_rmse, l->has_max_abs, l->has_psnr_min, l->has_max_bias};
    return given[k];
}

/* Whether the channel meets limit k; written as !(x <= limit) so that a NaN figure fails. */
static int meets_limit(const mb_image_channel_diff *d, const mb_compare_limits *l, int k)
{
    switch (k) {
    case 0: return d->rmse <= l->max_rmse;
    case 1: return d->max_abs <= l->max_abs;
    case 2: return d->psnr >= l->psnr_min;
    default: return fabs(d->bias) <= l->max_bias;
    }
}

static int channel_passes(const mb_image_channel_diff *d, const mb_compare_limits *l)
{
    for (int k = 0; k < 4; ++k)
        if (limit_given(l, k) && !meets_limit(d, l, k))
            return 0;
    return 1;
}

void mb_compare_over_limits(const mb_image_channel_diff *d, const mb_compare_limits *l, char *out, size_t size)
{
    static const char *const names[] = {"--max-rmse", "--max-abs", "--psnr-min", "--max-bias"};
    const double value[4] = {l->max_rmse, l->max_abs, l->psnr_min, l->max_bias};
    out[0] = 0;
    for (int k = 0; k < 4; ++k)
        if (limit_given(l, k) && !meets_limit(d, l, k)) {
            size_t n = strlen(out);
            snprintf(out + n, size - n, "%s%s %g", n ? ", " : "over ", names[k], value[k]);
        }
}

/* One grey panel per channel, side by side: row y of every panel, scaled by gain. */
typedef struct diff_panels {
    const mb_image *absdiff;
    float gain;
} diff_panels;

static void diff_panel_row(void *user, int y, float *row)
{
    const diff_panels *p = user;
    const mb_image *d = p->absdiff;
    const float *src = d->pixels + (size_t)y * (size_t)d->width * (size_t)d->channels;
    for (int c = 0; c < d->channels; ++c)
        for (int x = 0; x < d->width; ++x) {
            float v = src[(size_t)x * (size_t)d->channels + (size_t)c];
            row[(size_t)c * (size_t)d->width + (size_t)x] = isfinite(v) ? v * p->gain : 1.0f;
        }
}

static mb_result write_diff(mb_compare_pair *pr, const mb_image *absdiff, const char *path, mb_error *err)
{
    const char *inputs[2] = {pr->a, pr->b};
    mb_result r = mb_output_guard_check(inputs, 2, &path, 1, 1, NULL, NULL, err);
    if (r != MB_OK)
        return r;
    double largest = 0;
    for (int c = 0; c < pr->channels; ++c)
        if (isfinite(pr->diff[c].max_abs) && pr->diff[c].max_abs > largest)
            largest = pr->diff[c].max_abs;
    pr->diff_gain = largest > 0 ? 1.0 / largest : 1.0;
    if ((size_t)absdiff->width * (size_t)absdiff->channels > INT_MAX)
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: %d panels of %d texels are too wide", path,
                            absdiff->channels, absdiff->width);
    diff_panels panels = {absdiff, (float)pr->diff_gain};
    mb_image_write_options wo = {MB_FORMAT_DEFAULT, 1, 0, 0, 0};
    r = mb_image_write_rows(path, absdiff->width * absdiff->channels, absdiff->height, 1,
                            diff_panel_row, &panels, &wo, err);
    if (r == MB_OK)
        snprintf(pr->diff_path, sizeof pr->diff_path, "%s", path);
    return r;
}

/* Reads and compares one pair; writes its difference image to diff_path when not NULL.
 * Returns MB_ERR_OUTPUT only when the difference image could not be written (in err). */
static mb_result compare_pair(mb_compare_pair *pr, const mb_compare_limits *limits, const char *diff_path,
                              mb_error *err)
{
    mb_image a = {0}, b = {0}, absdiff = {0};
    mb_result r = mb_image_read(pr->a, &a, &pr->err);
    if (r == MB_OK)
        r = mb_image_read(pr->b, &b, &pr->err);
    if (r == MB_OK) {
        pr->width = a.width;
        pr->height = a.height;
        pr->channels = a.channels;
        pr->diff = calloc((size_t)a.channels, sizeof *pr->diff);
        pr->channel_pass = calloc((size_t)a.channels, 1);
        if (!pr->diff || !pr->channel_pass)
            r = mb_error_set(&pr->err, MB_ERR_NOMEM, "%s: out of memory", pr->name);
    }
    if (r == MB_OK) {
        mb_error cmp_err = {{0}};
        r = mb_image_compare(&a, &b, pr->diff, diff_path ? &absdiff : NULL, &cmp_err);
        if (r != MB_OK)
            mb_error_set(&pr->err, r, "%s and %s: %s", pr->a, pr->b, cmp_err.message);
    }
    if (r != MB_OK) {
        pr->status = MB_COMPARE_ERROR;
        pr->channels = 0;
        r = MB_OK;
    } else {
        pr->status = MB_COMPARE_PASS;
        for (int c = 0; c < pr->channels; ++c)
            if (!(pr->channel_pass[c] = (unsigned char)channel_passes(&pr->diff[c], limits)))
                pr->status = MB_COMPARE_FAIL;
        if (diff_path)
            r = write_diff(pr, &absdiff, diff_path, err);
    }
    mb_image_free(&a);
    mb_image_free(&b);
    mb_image_free(&absdiff);
    return r;
}

/* ---------------------------------------------------------------- folders */

static int is_image_name(const char *name)
{
    static const char *const exts[] = {".png", ".exr", ".tif", ".tiff", ".tga", ".jpg", ".jpeg"};
    size_t n = strlen(name);
    if (name[0] == '.') /* hidden, and every temporary of an atomic write (".x.tmp-PID") */
        return 0;
    for (size_t i = 0; i < sizeof exts / sizeof exts[0]; ++i) {
        size_t e = strlen(exts[i]);
        if (n > e && !strcasecmp(name + n - e, exts[i]))
            return 1;
    }
    return 0;
}

static int compare_names(const void *x, const void *y)
{
    return strcmp(*(char *const *)x, *(char *const *)y);
}

typedef struct name_list {
    char **names;
    size_t count;
} name_list;

static void name_list_free(name_list *l)
{
    for (size_t i = 0; i < l->count; ++i)
        free(l->names[i]);
    free(l->names);
    l->names = NULL;
    l->count = 0;
}

/* The image files directly in dir (regular files, symlinks followed), sorted by name. */
static mb_result list_images(const char *dir, name_list *out, mb_error *err)
{
    out->names = NULL;
    out->count = 0;
    char why[128];
    DIR *d = opendir(dir);
    if (!d)
        return mb_error_set(err, MB_ERR_INPUT, "%s: cannot read the folder: %s", dir, error_text(errno, why));
    size_t cap = 0;
    struct dirent *e;
    mb_result r = MB_OK;
    while (r == MB_OK && (e = readdir(d)) != NULL) {
        char path[PATH_MAX];
        struct stat st;
        if (!is_image_name(e->d_name) ||
            snprintf(path, sizeof path, "%s/%s", dir, e->d_name) >= (int)sizeof path ||
            stat(path, &st) != 0 || !S_ISREG(st.st_mode))
            continue;
        if (out->count == cap) {
            cap = cap ? 2 * cap : 16;
            char **grown = realloc(out->names, cap * sizeof *grown);
            if (!grown) {
                r = mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory listing the folder", dir);
                break;
            }
            out->names = grown;
        }
        if (!(out->names[out->count] = strdup(e->d_name)))
            r = mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory listing the folder", dir);
        else
            ++out->count;
    }
    closedir(d);
    if (r != MB_OK)
        name_list_free(out);
    else if (out->count)
        qsort(out->names, out->count, sizeof *out->names, compare_names);
    return r;
}

/* Pairs the two sorted lists by name: a name on one side only is a missing pair. */
static mb_result pair_folders(const char *a, const char *b, mb_compare_pair **pairs, size_t *count,
                              mb_error *err)
{
    name_list la, lb;
    mb_result r = list_images(a, &la, err);
    if (r != MB_OK)
        return r;
    if ((r = list_images(b, &lb, err)) != MB_OK) {
        name_list_free(&la);
        return r;
    }
    *count = 0;
    *pairs = calloc(la.count + lb.count + 1, sizeof **pairs);
    if (!*pairs) {
        r = mb_error_set(err, MB_ERR_NOMEM, "out of memory pairing %s and %s", a, b);
    } else if (la.count + lb.count == 0) {
        r = mb_error_set(err, MB_ERR_INPUT, "%s and %s: no image files in either folder", a, b);
    }
    for (size_t i = 0, j = 0; r == MB_OK && (i < la.count || j < lb.count);) {
        int order = i == la.count ? 1 : j == lb.count ? -1 : strcmp(la.names[i], lb.names[j]);
        mb_compare_pair *pr = &(*pairs)[(*count)++];
        const char *name = order <= 0 ? la.names[i] : lb.names[j];
        snprintf(pr->name, sizeof pr->name, "%s", name);
        snprintf(pr->a, sizeof pr->a, "%s/%s", a, name);
        snprintf(pr->b, sizeof pr->b, "%s/%s", b, name);
        pr->status = order < 0 ? MB_COMPARE_MISSING_B : order > 0 ? MB_COMPARE_MISSING_A : MB_COMPARE_PASS;
        i += order <= 0;
        j += order >= 0;
    }
    name_list_free(&la);
    name_list_free(&lb);
    return r;
}

/* Creates DIR if missing (one level) for the folder mode's difference images; refuses A or B. */
static mb_result prepare_diff_dir(const char *dir, const char *a, const char *b, mb_error *err)
{
    struct stat st;
    char why[128];
    if (mkdir(dir, 0777) != 0 && errno != EEXIST)
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: cannot create the folder: %s", dir, error_text(errno, why));
    if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode))
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: not a directory (--diff takes a folder when A and B are folders)", dir);
    char d[PATH_MAX], ra[PATH_MAX], rb[PATH_MAX];
    if (realpath(dir, d) && ((realpath(a, ra) && !strcmp(d, ra)) || (realpath(b, rb) && !strcmp(d, rb))))
        return mb_error_set(err, MB_ERR_USAGE, "%s: --diff would write into a compared folder; choose another", dir);
    return MB_OK;
}

/* ---------------------------------------------------------------- the comparison */

mb_result mb_compare_paths(const char *a, const char *b, const mb_compare_options *opts,
                           mb_compare_summary *out, mb_error *err)
{
    memset(out, 0, sizeof *out);
    const char *diff_dir = opts ? opts->diff_dir : NULL;
    if (opts)
        out->limits = opts->limits;
    mb_compare_limits *l = &out->limits;
    if (!l->has_max_rmse && !l->has_max_abs && !l->has_psnr_min && !l->has_max_bias) {
        l->has_max_abs = 1; /* no limit given: equal or nothing */
        l->max_abs = 0;
    }
    struct stat sa, sb;
    char why[128];
    const char *unreadable = stat(a, &sa) != 0 ? a : stat(b, &sb) != 0 ? b : NULL;
    if (unreadable)
        return mb_error_set(err, MB_ERR_INPUT, "%s: cannot read: %s", unreadable, error_text(errno, why));
    out->folders = S_ISDIR(sa.st_mode);
    if (out->folders != S_ISDIR(sb.st_mode)) {
        out->mismatched_kinds = 1;
        return mb_error_set(err, MB_ERR_USAGE, "%s is a folder but %s is not: compare two images or two folders",
                            out->folders ? a : b, out->folders ? b : a);
    }
    mb_result r = MB_OK;
    /* A folder with an interrupted commit (maskbake/output.h) is finished first: what is compared
     * is one whole output set. */
    if (out->folders && ((r = mb_output_dir_recover(a, err)) != MB_OK || (r = mb_output_dir_recover(b, err)) != MB_OK))
        return r;
    if (out->folders) {
        r = pair_folders(a, b, &out->pairs, &out->count, err);
        if (r == MB_OK && diff_dir)
            r = prepare_diff_dir(diff_dir, a, b, err);
    } else if (!(out->pairs = calloc(1, sizeof *out->pairs))) {
        r = mb_error_set(err, MB_ERR_NOMEM, "out of memory");
    } else {
        out->count = 1;
        snprintf(out->pairs->name, sizeof out->pairs->name, "%s vs %s", a, b);
        snprintf(out->pairs->a, sizeof out->pairs->a, "%s", a);
        snprintf(out->pairs->b, sizeof out->pairs->b, "%s", b);
    }
    for (size_t i = 0; r == MB_OK && i < out->count; ++i) {
        mb_compare_pair *pr = &out->pairs[i];
        if (pr->status != MB_COMPARE_PASS)
            continue; /* missing on one side */
        char path[PATH_MAX];
        const char *diff_path = NULL;
        if (diff_dir && !out->folders)
            diff_path = diff_dir;
        else if (diff_dir && snprintf(path, sizeof path, "%s/%s.diff.png", diff_dir, pr->name) < (int)sizeof path)
            diff_path = path;
        mb_error e = {{0}};
        mb_result wr = compare_pair(pr, l, diff_path, &e);
        if (wr != MB_OK && out->diff_result == MB_OK) {
            out->diff_result = wr; /* the first difference image not written (refused or failed) */
            out->diff_err = e;
        }
    }
    for (size_t i = 0; r == MB_OK && i < out->count; ++i)
        ++out->tally[out->pairs[i].status];
    return r;
}

void mb_compare_summary_free(mb_compare_summary *s)
{
    for (size_t i = 0; i < s->count; ++i) {
        free(s->pairs[i].diff);
        free(s->pairs[i].channel_pass);
    }
    free(s->pairs);
    s->pairs = NULL;
    s->count = 0;
}

void mb_compare_worst(const mb_compare_summary *s, size_t *pair, int *channel)
{
    *pair = s->count;
    *channel = 0;
    int worst_fails = 0;
    double worst_rmse = -1;
    for (size_t i = 0; i < s->count; ++i) {
        const mb_compare_pair *pr = &s->pairs[i];
        for (int c = 0; c < pr->channels; ++c) {
            const int fails = !pr->channel_pass[c];
            const double rmse = isnan(pr->diff[c].rmse) ? INFINITY : pr->diff[c].rmse;
            if (fails > worst_fails || (fails == worst_fails && rmse > worst_rmse)) {
                *pair = i;
                *channel = c;
                worst_fails = fails;
                worst_rmse = rmse;
            }
        }
    }
}

void mb_compare_verdict(const mb_compare_summary *s, char *out, size_t size)
{
    size_t failed = s->count - s->tally[MB_COMPARE_PASS], first = s->count;
    for (size_t i = 0; i < s->count && first == s->count; ++i)
        if (s->pairs[i].status == MB_COMPARE_ERROR || s->pairs[i].status == MB_COMPARE_MISSING_A ||
            s->pairs[i].status == MB_COMPARE_MISSING_B)
            first = i;
    size_t wp;
    int wc;
    mb_compare_worst(s, &wp, &wc);
    if (!failed) {
        snprintf(out, size, "pass");
        return;
    }
    if (first < s->count) { /* an unreadable or one-sided file says more than any figure */
        const mb_compare_pair *pr = &s->pairs[first];
        if (pr->status == MB_COMPARE_ERROR)
            snprintf(out, size, "%s", pr->err.message);
        else
            snprintf(out, size, "%s: only in %s", pr->name, pr->status == MB_COMPARE_MISSING_A ? pr->b : pr->a);
    } else {
        const mb_compare_pair *pr = &s->pairs[wp];
        const mb_image_channel_diff *d = &pr->diff[wc];
        char buf[16], over[160];
        mb_compare_over_limits(d, &s->limits, over, sizeof over);
        snprintf(out, size, "%s %s: rmse %.6f, max_abs %.6f at (%d, %d), bias %+.6f, psnr %.2f dB: %s", pr->name,
                 mb_compare_channel_name(wc, pr->channels, buf), d->rmse, d->max_abs, d->max_x, d->max_y, d->bias,
                 d->psnr, over);
    }
    if (failed > 1) {
        size_t n = strlen(out);
        snprintf(out + n, size - n, " (+%zu more file%s failed)", failed - 1, failed == 2 ? "" : "s");
    }
}
