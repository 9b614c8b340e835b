/* compare.h - regression checks of two images or two output folders, in process (CLI only):
 * the piece behind `maskbake compare` (cli/cmd_compare.c) and `maskbake batch --golden`
 * (cli/cmd_batch.c). Thread-safe: no static or global state; every result lives in the
 * caller's mb_compare_summary. Figures come from mb_image_compare (pack/image_oiio.cpp). */
#ifndef MB_CLI_COMPARE_H
#define MB_CLI_COMPARE_H

#include "maskbake.h"
#include "maskbake/image.h"

#include <limits.h>
#include <stddef.h>

/* The limits every channel must meet. Zero-initialised: no limit given, which means the
 * images must be equal (as if max_abs = 0 were given). A limit counts only when its has_ flag
 * is set, so 0 is a valid limit. */
typedef struct mb_compare_limits {
    double max_rmse, max_abs, psnr_min, max_bias;
    int has_max_rmse, has_max_abs, has_psnr_min, has_max_bias;
} mb_compare_limits;

typedef enum mb_compare_status {
    MB_COMPARE_PASS,
    MB_COMPARE_FAIL,      /* a channel over a limit */
    MB_COMPARE_MISSING_A, /* the name is in B's folder only */
    MB_COMPARE_MISSING_B, /* the name is in A's folder only */
    MB_COMPARE_ERROR,     /* unreadable, or sizes or channel counts differ (err says which) */
    MB_COMPARE_STATUS_COUNT
} mb_compare_status;

/* "pass", "fail", "missing_in_a", "missing_in_b", "error". */
const char *mb_compare_status_name(mb_compare_status s);

/* One image pair and what comparing it found. */
typedef struct mb_compare_pair {
    char name[NAME_MAX + 1];     /* the file name (folders), or "A vs B" (images) */
    char a[PATH_MAX], b[PATH_MAX];
    mb_compare_status status;
    int width, height, channels; /* channels 0 when not read */
    mb_image_channel_diff *diff; /* channels entries */
    unsigned char *channel_pass; /* channels entries */
    char diff_path[PATH_MAX];    /* the difference image written, else empty */
    double diff_gain;
    mb_error err;                /* status MB_COMPARE_ERROR */
} mb_compare_pair;

typedef struct mb_compare_summary {
    mb_compare_limits limits;    /* as applied (no limit given: has_max_abs with 0) */
    int folders;                 /* A and B were folders */
    int mismatched_kinds;        /* the MB_ERR_USAGE was a folder against a file */
    mb_compare_pair *pairs;      /* count entries, sorted by name; free with mb_compare_summary_free */
    size_t count;
    size_t tally[MB_COMPARE_STATUS_COUNT];
    mb_result diff_result;       /* the first difference image not written, else MB_OK */
    mb_error diff_err;
} mb_compare_summary;

/* Compares the images a and b, or every image file (.png .exr .tif .tiff .tga .jpg .jpeg, not
 * hidden) directly in the folders a and b, matched by name. With diff_dir (may be NULL) it
 * writes |A - B| panels: to diff_dir itself for two images, to diff_dir/NAME.diff.png (diff_dir
 * created, one level) for folders. Returns MB_OK when out holds the pairs (each with its
 * status, even if over a limit); else one line in err: MB_ERR_INPUT a path unreadable or no
 * image in either folder, MB_ERR_USAGE a folder against a file or diff_dir inside a compared
 * folder, MB_ERR_OUTPUT diff_dir not creatable, MB_ERR_NOMEM. Free out in every case. */
mb_result mb_compare_paths(const char *a, const char *b, const mb_compare_limits *limits,
                           const char *diff_dir, mb_compare_summary *out, mb_error *err);

void mb_compare_summary_free(mb_compare_summary *s);

/* The channel's name in a channels-channel image: Y, Y A, R G B A, then the index in buf. */
const char *mb_compare_channel_name(int c, int channels, char buf[16]);

/* The limits the channel went over, as "over --max-rmse 0.01, --max-bias 0.002" (empty when
 * it passes). */
void mb_compare_over_limits(const mb_image_channel_diff *d, const mb_compare_limits *l, char *out,
                            size_t size);

/* The pair and channel to name first in a verdict: the failing channel (of a pair over a
 * limit) with the largest RMSE, else the compared channel with the largest RMSE. *pair is
 * count when no pair has channels (all missing or unreadable). */
void mb_compare_worst(const mb_compare_summary *s, size_t *pair, int *channel);

/* One line for a log or a CI failure message: "pass", or what failed first: "mask.png G:
 * max_abs 0.0392 over --max-abs 0 (rmse 0.0123, psnr 38.2 dB)", "orm.png: only in B", or
 * a pair's error; followed by "(+N more pairs failed)" when several did. */
void mb_compare_verdict(const mb_compare_summary *s, char *out, size_t size);

/* Parses a limit option's value ("--max-rmse" etc., the option name as given) into limits.
 * Returns 0, or fills err (MB_ERR_USAGE: not a number, or negative where that is meaningless)
 * and returns 1. Unknown option names return 1 too. */
int mb_compare_parse_limit(const char *option, const char *text, mb_compare_limits *limits, mb_error *err);

#endif
