/* cmd_compare.c - `maskbake compare A B`: regression checks of two images or of two output
 * folders, with per-channel figures from OIIO (mb_image_compare in pack/image_oiio.cpp). */
#define _XOPEN_SOURCE 700
#include "cli/cli.h"
#include "cli/output_guard.h"
#include "pack/image_oiio.h"

#include <dirent.h>
#include <errno.h>
#include <getopt.h>
#include <jansson.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

static const char *const cmd = "compare";

static void print_help(void)
{
    printf(
        "usage: maskbake compare A B [--max-rmse X] [--max-abs Y] [--psnr-min Z] [--max-bias W]\n"
        "                            [--diff OUT] [--json]\n"
        "\n"
        "Compares two images, or two folders (every image file present in both, matched by\n"
        "name; .png .exr .tif .tiff .tga .jpg .jpeg; other files such as model.gltf are not\n"
        "compared), channel by channel with OpenImageIO. Values are in the files' normalised\n"
        "units (8-bit code / 255, 16-bit code / 65535, float as stored); 4-channel PNGs are\n"
        "read with unassociated alpha, so R, G, B are never multiplied by A.\n"
        "\n"
        "Per channel it reports the RMSE, the largest absolute error and where it is, the\n"
        "bias (mean of A minus mean of B) and the PSNR (20 log10(1 / RMSE), peak 1). Every\n"
        "channel must meet every limit given; with no limit at all, the images must be equal.\n"
        "\n"
        "limits:\n"
        "  --max-rmse X   RMSE <= X\n"
        "  --max-abs Y    largest |A - B| <= Y\n"
        "  --psnr-min Z   PSNR >= Z dB (identical channels have infinite PSNR)\n"
        "  --max-bias W   |mean(A) - mean(B)| <= W: a systematic shift that noise would hide\n"
        "                 from the RMSE\n"
        "\n"
        "output:\n"
        "  --diff OUT     write the difference image: one grey panel per channel, side by side\n"
        "                 in channel order, |A - B| times one gain (1 / the largest finite\n"
        "                 error, printed; non-finite errors are white). With folders, OUT is a\n"
        "                 directory (created if missing) receiving NAME.diff.png per pair.\n"
        "                 Never written over A or B.\n"
        "  --json         print one JSON object instead of text: {\"a\", \"b\", \"result\",\n"
        "                 \"limits\", \"files\": [{\"name\", \"status\", \"a\", \"b\", \"width\",\n"
        "                 \"height\", \"channels\": [{\"name\", \"rmse\", \"max_abs\", \"max_at\",\n"
        "                 \"mean_abs\", \"bias\", \"psnr\", \"pass\"}], \"diff\", \"diff_gain\",\n"
        "                 \"error\"}]}; status is pass, fail, missing_in_a, missing_in_b or\n"
        "                 error; a non-finite number is null (psnr null with rmse 0: identical)\n"
        "  -h, --help     this text\n"
        "\n"
        "exit codes: 0 every pair within the limits, 1 a pair over a limit or an image missing\n"
        "on one side, 2 usage, 3 an image unreadable or the two differ in size or channel\n"
        "count (or no image in either folder), 4 a difference image not written\n");
}

typedef struct compare_limits {
    double max_rmse, max_abs, psnr_min, max_bias; /* NAN when not given */
} compare_limits;

typedef enum pair_status { PAIR_PASS, PAIR_FAIL, PAIR_MISSING_A, PAIR_MISSING_B, PAIR_ERROR } pair_status;

static const char *const status_names[] = {"pass", "fail", "missing_in_a", "missing_in_b", "error"};

/* One image pair and what comparing it found. */
typedef struct pair_result {
    char name[NAME_MAX + 1];
    char a[PATH_MAX], b[PATH_MAX];
    pair_status status;
    int width, height, channels;
    mb_image_channel_diff *diff;  /* channels entries */
    unsigned char *channel_pass;  /* channels entries */
    char diff_path[PATH_MAX];     /* empty when none was written */
    double diff_gain;
    mb_error err;
} pair_result;

static const char *channel_name(int c, int channels, char buf[16])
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

static int channel_passes(const mb_image_channel_diff *d, const compare_limits *l)
{
    /* Written as !(x <= limit) so that a NaN figure fails. */
    if (!isnan(l->max_rmse) && !(d->rmse <= l->max_rmse))
        return 0;
    if (!isnan(l->max_abs) && !(d->max_abs <= l->max_abs))
        return 0;
    if (!isnan(l->psnr_min) && !(d->psnr >= l->psnr_min))
        return 0;
    if (!isnan(l->max_bias) && !(fabs(d->bias) <= l->max_bias))
        return 0;
    return 1;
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

static mb_result write_diff(pair_result *pr, const mb_image *absdiff, const char *path, mb_error *err)
{
    const char *inputs[2] = {pr->a, pr->b};
    mb_result r = mb_output_guard_check(inputs, 2, &path, 1, 1, err);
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
    mb_image_write_options wo = {MB_FORMAT_DEFAULT, 1, 0};
    r = mb_image_write_rows(path, absdiff->width * absdiff->channels, absdiff->height, 1,
                            diff_panel_row, &panels, &wo, err);
    if (r == MB_OK)
        snprintf(pr->diff_path, sizeof pr->diff_path, "%s", path);
    return r;
}

/* Reads and compares one pair; writes its difference image to diff_path when not NULL.
 * Returns MB_ERR_OUTPUT only when the difference image could not be written (in err). */
static mb_result compare_pair(pair_result *pr, const compare_limits *limits, const char *diff_path,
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
        pr->status = PAIR_ERROR;
        pr->channels = 0;
        r = MB_OK;
    } else {
        pr->status = PAIR_PASS;
        for (int c = 0; c < pr->channels; ++c)
            if (!(pr->channel_pass[c] = (unsigned char)channel_passes(&pr->diff[c], limits)))
                pr->status = PAIR_FAIL;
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
    DIR *d = opendir(dir);
    if (!d)
        return mb_error_set(err, MB_ERR_INPUT, "%s: cannot read the folder: %s", dir, strerror(errno));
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
static mb_result pair_folders(const char *a, const char *b, pair_result **pairs, size_t *count,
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
        pair_result *pr = &(*pairs)[(*count)++];
        const char *name = order <= 0 ? la.names[i] : lb.names[j];
        snprintf(pr->name, sizeof pr->name, "%s", name);
        snprintf(pr->a, sizeof pr->a, "%s/%s", a, name);
        snprintf(pr->b, sizeof pr->b, "%s/%s", b, name);
        pr->status = order < 0 ? PAIR_MISSING_B : order > 0 ? PAIR_MISSING_A : PAIR_PASS;
        i += order <= 0;
        j += order >= 0;
    }
    name_list_free(&la);
    name_list_free(&lb);
    return r;
}

/* ---------------------------------------------------------------- reporting */

static json_t *number_or_null(double v)
{
    return isfinite(v) ? json_real(v) : json_null();
}

static json_t *limit_json(double v)
{
    return isnan(v) ? json_null() : json_real(v);
}

static void print_json(const char *a, const char *b, const compare_limits *l, const pair_result *pairs,
                       size_t count, const char *result)
{
    json_t *root = json_object(), *limits = json_object(), *files = json_array();
    json_object_set_new(root, "a", json_string(a));
    json_object_set_new(root, "b", json_string(b));
    json_object_set_new(root, "result", json_string(result));
    json_object_set_new(limits, "max_rmse", limit_json(l->max_rmse));
    json_object_set_new(limits, "max_abs", limit_json(l->max_abs));
    json_object_set_new(limits, "psnr_min", limit_json(l->psnr_min));
    json_object_set_new(limits, "max_bias", limit_json(l->max_bias));
    json_object_set_new(root, "limits", limits);
    json_object_set_new(root, "files", files);
    for (size_t i = 0; i < count; ++i) {
        const pair_result *pr = &pairs[i];
        json_t *f = json_object(), *chans = json_array();
        json_object_set_new(f, "name", json_string(pr->name));
        json_object_set_new(f, "status", json_string(status_names[pr->status]));
        json_object_set_new(f, "a", json_string(pr->a));
        json_object_set_new(f, "b", json_string(pr->b));
        if (pr->channels) {
            json_object_set_new(f, "width", json_integer(pr->width));
            json_object_set_new(f, "height", json_integer(pr->height));
        }
        for (int c = 0; c < pr->channels; ++c) {
            const mb_image_channel_diff *d = &pr->diff[c];
            char buf[16];
            json_t *ch = json_object();
            json_object_set_new(ch, "name", json_string(channel_name(c, pr->channels, buf)));
            json_object_set_new(ch, "rmse", number_or_null(d->rmse));
            json_object_set_new(ch, "max_abs", number_or_null(d->max_abs));
            json_object_set_new(ch, "max_at", json_pack("[ii]", d->max_x, d->max_y));
            json_object_set_new(ch, "mean_abs", number_or_null(d->mean_abs));
            json_object_set_new(ch, "bias", number_or_null(d->bias));
            json_object_set_new(ch, "psnr", number_or_null(d->psnr));
            json_object_set_new(ch, "pass", json_boolean(pr->channel_pass[c]));
            json_array_append_new(chans, ch);
        }
        json_object_set_new(f, "channels", chans);
        json_object_set_new(f, "diff", pr->diff_path[0] ? json_string(pr->diff_path) : json_null());
        json_object_set_new(f, "diff_gain", pr->diff_path[0] ? json_real(pr->diff_gain) : json_null());
        json_object_set_new(f, "error", pr->status == PAIR_ERROR ? json_string(pr->err.message) : json_null());
        json_array_append_new(files, f);
    }
    json_dumpf(root, stdout, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(8));
    fputc('\n', stdout);
    json_decref(root);
}

/* The limits a channel went over, as "rmse, bias" (empty when it passes). */
static void over_limits(const mb_image_channel_diff *d, const compare_limits *l, char *out, size_t size)
{
    compare_limits one = {NAN, NAN, NAN, NAN};
    out[0] = 0;
    const char *names[] = {"--max-rmse", "--max-abs", "--psnr-min", "--max-bias"};
    const double *given = &l->max_rmse;
    for (int k = 0; k < 4; ++k) {
        if (isnan(given[k]))
            continue;
        (&one.max_rmse)[k] = given[k];
        if (!channel_passes(d, &one)) {
            size_t n = strlen(out);
            snprintf(out + n, size - n, "%s%s %g", n ? ", " : "over ", names[k], given[k]);
        }
        (&one.max_rmse)[k] = NAN;
    }
}

static void print_text(const compare_limits *l, const pair_result *pairs, size_t count)
{
    static const char *const labels[] = {"ok", "FAIL", "MISSING in A", "MISSING in B", "ERROR"};
    for (size_t i = 0; i < count; ++i) {
        const pair_result *pr = &pairs[i];
        if (pr->channels)
            printf("%s: %s (%d x %d, %d channel%s)\n", pr->name, labels[pr->status], pr->width,
                   pr->height, pr->channels, pr->channels == 1 ? "" : "s");
        else
            printf("%s: %s%s%s\n", pr->name, labels[pr->status], pr->status == PAIR_ERROR ? ": " : "",
                   pr->status == PAIR_ERROR ? pr->err.message : "");
        for (int c = 0; c < pr->channels; ++c) {
            const mb_image_channel_diff *d = &pr->diff[c];
            char buf[16], over[160];
            over_limits(d, l, over, sizeof over);
            printf("  %-2s rmse %.6f  max %.6f at (%d, %d)  bias %+.6f  psnr %.2f dB%s%s\n",
                   channel_name(c, pr->channels, buf), d->rmse, d->max_abs, d->max_x, d->max_y,
                   d->bias, d->psnr, over[0] ? "  " : "", over);
        }
        if (pr->diff_path[0])
            printf("  difference image: %s (gain %.6g)\n", pr->diff_path, pr->diff_gain);
    }
}

/* ---------------------------------------------------------------- the command */

static int parse_limit(const char *name, const char *text, int may_be_negative, double *out)
{
    if (!mb_cli_parse_double(text, out) || (!may_be_negative && *out < 0))
        return mb_cli_usage_error(cmd, "%s: '%s' is not a number%s", name, text,
                                  may_be_negative ? "" : " >= 0");
    return -1;
}

/* Creates DIR if missing (one level) for the folder mode's difference images; refuses A or B. */
static mb_result prepare_diff_dir(const char *dir, const char *a, const char *b, mb_error *err)
{
    struct stat st;
    if (mkdir(dir, 0777) != 0 && errno != EEXIST)
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: cannot create the folder: %s", dir, strerror(errno));
    if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode))
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: not a directory (--diff takes a folder when A and B are folders)", dir);
    char d[PATH_MAX], ra[PATH_MAX], rb[PATH_MAX];
    if (realpath(dir, d) && ((realpath(a, ra) && !strcmp(d, ra)) || (realpath(b, rb) && !strcmp(d, rb))))
        return mb_error_set(err, MB_ERR_USAGE, "%s: --diff would write into a compared folder; choose another", dir);
    return MB_OK;
}

enum { OPT_MAX_RMSE = 256, OPT_MAX_ABS, OPT_PSNR_MIN, OPT_MAX_BIAS, OPT_DIFF, OPT_JSON };

int mb_cmd_compare(int argc, char **argv)
{
    static const struct option long_options[] = {
        {"max-rmse", required_argument, NULL, OPT_MAX_RMSE},
        {"max-abs", required_argument, NULL, OPT_MAX_ABS},
        {"psnr-min", required_argument, NULL, OPT_PSNR_MIN},
        {"max-bias", required_argument, NULL, OPT_MAX_BIAS},
        {"diff", required_argument, NULL, OPT_DIFF},
        {"json", no_argument, NULL, OPT_JSON},
        {"help", no_argument, NULL, 'h'},
        {NULL, 0, NULL, 0},
    };
    compare_limits limits = {NAN, NAN, NAN, NAN};
    const char *diff = NULL;
    int json = 0, code = -1, c;
    optind = 1;
    opterr = 0;
    while (code < 0 && (c = getopt_long(argc, argv, ":h", long_options, NULL)) != -1) {
        switch (c) {
        case OPT_MAX_RMSE: code = parse_limit("--max-rmse", optarg, 0, &limits.max_rmse); break;
        case OPT_MAX_ABS: code = parse_limit("--max-abs", optarg, 0, &limits.max_abs); break;
        case OPT_PSNR_MIN: code = parse_limit("--psnr-min", optarg, 1, &limits.psnr_min); break;
        case OPT_MAX_BIAS: code = parse_limit("--max-bias", optarg, 0, &limits.max_bias); break;
        case OPT_DIFF: diff = optarg; break;
        case OPT_JSON: json = 1; break;
        default: code = mb_cli_option_default(cmd, c, argv, print_help); break;
        }
    }
    if (code >= 0)
        return code;
    if (argc - optind != 2)
        return mb_cli_usage_error(cmd, "needs two images or two folders, A and B (%d given)", argc - optind);
    const char *a = argv[optind], *b = argv[optind + 1];
    if (isnan(limits.max_rmse) && isnan(limits.max_abs) && isnan(limits.psnr_min) && isnan(limits.max_bias))
        limits.max_abs = 0; /* no limit given: equal or nothing */

    mb_error err = {{0}};
    struct stat sa, sb;
    const char *unreadable = stat(a, &sa) != 0 ? a : stat(b, &sb) != 0 ? b : NULL;
    if (unreadable) {
        mb_error_set(&err, MB_ERR_INPUT, "%s: cannot read: %s", unreadable, strerror(errno));
        return mb_cli_fail(cmd, MB_ERR_INPUT, &err);
    }
    int folders = S_ISDIR(sa.st_mode);
    if (folders != S_ISDIR(sb.st_mode))
        return mb_cli_usage_error(cmd, "%s is a %s but %s is not: compare two images or two folders",
                                  folders ? a : b, "folder", folders ? b : a);

    pair_result *pairs = NULL;
    size_t count = 0;
    mb_result r = MB_OK;
    if (folders) {
        r = pair_folders(a, b, &pairs, &count, &err);
        if (r == MB_OK && diff)
            r = prepare_diff_dir(diff, a, b, &err);
    } else if (!(pairs = calloc(1, sizeof *pairs))) {
        r = mb_error_set(&err, MB_ERR_NOMEM, "out of memory");
    } else {
        count = 1;
        snprintf(pairs->name, sizeof pairs->name, "%s vs %s", a, b);
        snprintf(pairs->a, sizeof pairs->a, "%s", a);
        snprintf(pairs->b, sizeof pairs->b, "%s", b);
    }
    mb_result write_result = MB_OK;
    mb_error write_err = {{0}};
    for (size_t i = 0; r == MB_OK && i < count; ++i) {
        pair_result *pr = &pairs[i];
        if (pr->status != PAIR_PASS)
            continue; /* missing on one side */
        char path[PATH_MAX];
        const char *diff_path = NULL;
        if (diff && !folders)
            diff_path = diff;
        else if (diff && snprintf(path, sizeof path, "%s/%s.diff.png", diff, pr->name) < (int)sizeof path)
            diff_path = path;
        mb_error e = {{0}};
        mb_result wr = compare_pair(pr, &limits, diff_path, &e);
        if (wr != MB_OK && write_result == MB_OK) {
            write_result = wr; /* the first difference image not written (refused or failed) */
            write_err = e;
        }
    }
    if (r != MB_OK) {
        for (size_t i = 0; i < count; ++i) {
            free(pairs[i].diff);
            free(pairs[i].channel_pass);
        }
        free(pairs);
        return mb_cli_fail(cmd, r, &err);
    }

    size_t tally[5] = {0};
    for (size_t i = 0; i < count; ++i)
        ++tally[pairs[i].status];
    size_t errors = tally[PAIR_ERROR], failures = tally[PAIR_FAIL] + tally[PAIR_MISSING_A] + tally[PAIR_MISSING_B];
    const char *result = errors ? "error" : failures ? "fail" : "pass";
    if (json)
        print_json(a, b, &limits, pairs, count, result);
    else
        print_text(&limits, pairs, count);
    for (size_t i = 0; i < count; ++i) {
        if (pairs[i].status == PAIR_ERROR)
            fprintf(stderr, "maskbake compare: %s\n", pairs[i].err.message);
        else if (pairs[i].status == PAIR_MISSING_A || pairs[i].status == PAIR_MISSING_B)
            fprintf(stderr, "maskbake compare: %s: only in %s\n", pairs[i].name,
                    pairs[i].status == PAIR_MISSING_A ? b : a);
    }
    if (!json)
        printf("compare: %zu pair%s: %zu within the limits, %zu over a limit, %zu missing on one side, "
               "%zu unreadable or mismatched -> %s\n",
               count, count == 1 ? "" : "s", tally[PAIR_PASS], tally[PAIR_FAIL],
               tally[PAIR_MISSING_A] + tally[PAIR_MISSING_B], errors, result);
    for (size_t i = 0; i < count; ++i) {
        free(pairs[i].diff);
        free(pairs[i].channel_pass);
    }
    free(pairs);
    if (errors)
        return mb_result_exit_code(MB_ERR_INPUT);
    if (write_result != MB_OK)
        return mb_cli_fail(cmd, write_result, &write_err);
    return failures ? 1 : 0;
}
