/* cmd_compare.c - `maskbake compare A B`: regression checks of two images or of two output
 * folders (mb_compare_paths, maskbake/compare.h), printed as text or JSON. */
#define _XOPEN_SOURCE 700
#include "cli/cli.h"
#include "maskbake/compare.h"

#include <getopt.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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

/* ---------------------------------------------------------------- reporting */

static json_t *number_or_null(double v)
{
    return isfinite(v) ? json_real(v) : json_null();
}

static json_t *limit_json(int given, double v)
{
    return given ? json_real(v) : json_null();
}

static void print_json(const char *a, const char *b, const mb_compare_summary *s, const char *result)
{
    const mb_compare_limits *l = &s->limits;
    json_t *root = json_object(), *limits = json_object(), *files = json_array();
    json_object_set_new(root, "a", json_string(a));
    json_object_set_new(root, "b", json_string(b));
    json_object_set_new(root, "result", json_string(result));
    json_object_set_new(limits, "max_rmse", limit_json(l->has_max_rmse, l->max_rmse));
    json_object_set_new(limits, "max_abs", limit_json(l->has_max_abs, l->max_abs));
    json_object_set_new(limits, "psnr_min", limit_json(l->has_psnr_min, l->psnr_min));
    json_object_set_new(limits, "max_bias", limit_json(l->has_max_bias, l->max_bias));
    json_object_set_new(root, "limits", limits);
    json_object_set_new(root, "files", files);
    for (size_t i = 0; i < s->count; ++i) {
        const mb_compare_pair *pr = &s->pairs[i];
        json_t *f = json_object(), *chans = json_array();
        json_object_set_new(f, "name", json_string(pr->name));
        json_object_set_new(f, "status", json_string(mb_compare_status_name(pr->status)));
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
            json_object_set_new(ch, "name", json_string(mb_compare_channel_name(c, pr->channels, buf)));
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
        json_object_set_new(f, "error", pr->status == MB_COMPARE_ERROR ? json_string(pr->err.message) : json_null());
        json_array_append_new(files, f);
    }
    json_dumpf(root, stdout, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(8));
    fputc('\n', stdout);
    json_decref(root);
}

static void print_text(const mb_compare_summary *s)
{
    static const char *const labels[] = {"ok", "FAIL", "MISSING in A", "MISSING in B", "ERROR"};
    for (size_t i = 0; i < s->count; ++i) {
        const mb_compare_pair *pr = &s->pairs[i];
        if (pr->channels)
            printf("%s: %s (%d x %d, %d channel%s)\n", pr->name, labels[pr->status], pr->width,
                   pr->height, pr->channels, pr->channels == 1 ? "" : "s");
        else
            printf("%s: %s%s%s\n", pr->name, labels[pr->status], pr->status == MB_COMPARE_ERROR ? ": " : "",
                   pr->status == MB_COMPARE_ERROR ? pr->err.message : "");
        for (int c = 0; c < pr->channels; ++c) {
            const mb_image_channel_diff *d = &pr->diff[c];
            char buf[16], over[160];
            mb_compare_over_limits(d, &s->limits, over, sizeof over);
            printf("  %-2s rmse %.6f  max %.6f at (%d, %d)  bias %+.6f  psnr %.2f dB%s%s\n",
                   mb_compare_channel_name(c, pr->channels, buf), d->rmse, d->max_abs, d->max_x, d->max_y,
                   d->bias, d->psnr, over[0] ? "  " : "", over);
        }
        if (pr->diff_path[0])
            printf("  difference image: %s (gain %.6g)\n", pr->diff_path, pr->diff_gain);
    }
}

/* ---------------------------------------------------------------- the command */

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
    mb_compare_options opts = {0};
    mb_error err = {{0}};
    int json = 0, code = -1, c, index = 0;
    optind = 1;
    opterr = 0;
    while (code < 0 && (c = getopt_long(argc, argv, ":h", long_options, &index)) != -1) {
        switch (c) {
        case OPT_MAX_RMSE:
        case OPT_MAX_ABS:
        case OPT_PSNR_MIN:
        case OPT_MAX_BIAS: {
            char option[32];
            snprintf(option, sizeof option, "--%s", long_options[c - OPT_MAX_RMSE].name);
            if (mb_cli_parse_compare_limit(option, optarg, &opts.limits, &err))
                code = mb_cli_usage_error(cmd, "%s", err.message);
            break;
        }
        case OPT_DIFF: opts.diff_dir = optarg; break;
        case OPT_JSON: json = 1; break;
        default: code = mb_cli_option_default(cmd, c, argv, print_help); break;
        }
    }
    if (code >= 0)
        return code;
    if (argc - optind != 2)
        return mb_cli_usage_error(cmd, "needs two images or two folders, A and B (%d given)", argc - optind);
    const char *a = argv[optind], *b = argv[optind + 1];

    mb_compare_summary s;
    mb_result r = mb_compare_paths(a, b, &opts, &s, &err);
    if (r != MB_OK) {
        const int mismatched = s.mismatched_kinds;
        mb_compare_summary_free(&s);
        return mismatched ? mb_cli_usage_error(cmd, "%s", err.message) : mb_cli_fail(cmd, r, &err);
    }
    const size_t errors = s.tally[MB_COMPARE_ERROR];
    const size_t missing = s.tally[MB_COMPARE_MISSING_A] + s.tally[MB_COMPARE_MISSING_B];
    const size_t failures = s.tally[MB_COMPARE_FAIL] + missing;
    const char *result = errors ? "error" : failures ? "fail" : "pass";
    if (json)
        print_json(a, b, &s, result);
    else
        print_text(&s);
    for (size_t i = 0; i < s.count; ++i) {
        const mb_compare_pair *pr = &s.pairs[i];
        if (pr->status == MB_COMPARE_ERROR)
            fprintf(stderr, "maskbake compare: %s\n", pr->err.message);
        else if (pr->status == MB_COMPARE_MISSING_A || pr->status == MB_COMPARE_MISSING_B)
            fprintf(stderr, "maskbake compare: %s: only in %s\n", pr->name, pr->status == MB_COMPARE_MISSING_A ? b : a);
    }
    if (!json)
        printf("compare: %zu pair%s: %zu within the limits, %zu over a limit, %zu missing on one side, "
               "%zu unreadable or mismatched -> %s\n",
               s.count, s.count == 1 ? "" : "s", s.tally[MB_COMPARE_PASS], s.tally[MB_COMPARE_FAIL], missing,
               errors, result);
    const mb_result write_result = s.diff_result;
    const mb_error write_err = s.diff_err;
    mb_compare_summary_free(&s);
    if (errors)
        return mb_result_exit_code(MB_ERR_INPUT);
    if (write_result != MB_OK)
        return mb_cli_fail(cmd, write_result, &write_err);
    return failures ? 1 : 0;
}
