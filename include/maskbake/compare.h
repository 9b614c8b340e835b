/* maskbake/compare.h - regression checks of two images or two output folders (pack/compare.c):
 * the piece behind `maskbake compare` and `maskbake batch --golden`. Folder files are paired
 * by name, each pair is compared with mb_image_compare (maskbake/image.h) and judged against
 * the limits, and the difference images are written. Thread-safe: no static or global state;
 * every result lives in the caller's mb_compare_summary. Conventions as in maskbake.h. Messages
 * name the limits as the command's options do ("--max-rmse").
 */
#ifndef MASKBAKE_COMPARE_H
#define MASKBAKE_COMPARE_H

#include "maskbake.h"
#include "maskbake/image.h"

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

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

/* The status's name in reports: "pass", "fail", "missing_in_a", "missing_in_b", "error"
 * ("error" for a value out of range too). */
const char *mb_compare_status_name(mb_compare_status s);

/* The sizes of a pair's name and paths, with the terminator: Linux's NAME_MAX + 1 and
 * PATH_MAX, fixed so the struct's layout does not depend on the includer's feature macros. */
#define MB_COMPARE_NAME_SIZE 256
#define MB_COMPARE_PATH_SIZE 4096

/* One image pair and what comparing it found. */
typedef struct mb_compare_pair {
    char name[MB_COMPARE_NAME_SIZE]; /* the file name (folders), or "A vs B" (images) */
    char a[MB_COMPARE_PATH_SIZE], b[MB_COMPARE_PATH_SIZE];
    mb_compare_status status;
    int width, height, channels; /* channels 0 when not read */
    mb_image_channel_diff *diff; /* channels entries */
    unsigned char *channel_pass; /* channels entries */
    char diff_path[MB_COMPARE_PATH_SIZE]; /* the difference image written, else empty */
    double diff_gain;
    mb_error err;                /* status MB_COMPARE_ERROR */
} mb_compare_pair;

/* What mb_compare_paths found: the pairs, their tally, and the first difference image that could
 * not be written (which does not change any pair's status). */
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

/* How to compare. Zero-initialised (or NULL): the images must be equal, no difference image. */
typedef struct mb_compare_options {
    mb_compare_limits limits;
    const char *diff_dir;        /* where the |A - B| panels go (see mb_compare_paths), or NULL */
} mb_compare_options;

/* Compares the images a and b, or every image file (.png .exr .tif .tiff .tga .jpg .jpeg, not
 * hidden) directly in the folders a and b, matched by name (a folder with an interrupted commit,
 * maskbake/output.h, is finished first). With opts->diff_dir it writes |A - B| panels: to
 * diff_dir itself for two images, to diff_dir/NAME.diff.png (diff_dir created, one level) for
 * folders. Returns MB_OK when out holds the pairs (each with its status, even if over a limit);
 * else one line in err: MB_ERR_INPUT a path unreadable or no image in either folder,
 * MB_ERR_USAGE a folder against a file (out->mismatched_kinds set) or diff_dir inside a
 * compared folder, MB_ERR_OUTPUT diff_dir not creatable, MB_ERR_NOMEM. Free out in every case. */
mb_result mb_compare_paths(const char *a, const char *b, const mb_compare_options *opts,
                           mb_compare_summary *out, mb_error *err);

/* Releases what mb_compare_paths allocated in s (s may be zero-initialised); s is left empty. */
void mb_compare_summary_free(mb_compare_summary *s);

/* The name of channel c in an image of the given channel count: Y; Y A; R G B A; beyond four
 * the index, written into buf (the returned pointer is buf or a constant). */
const char *mb_compare_channel_name(int c, int channels, char buf[16]);

/* The limits the channel went over, as "over --max-rmse 0.01, --max-bias 0.002" (empty when
 * it passes). */
void mb_compare_over_limits(const mb_image_channel_diff *d, const mb_compare_limits *l, char *out,
                            size_t size);

/* The pair and channel to name first in a verdict: the failing channel (of a pair over a
 * limit) with the largest RMSE, else the compared channel with the largest RMSE. *pair is
 * count when no pair has channels (all missing or unreadable). */
void mb_compare_worst(const mb_compare_summary *s, size_t *pair, int *channel);

/* One line for a log or a CI failure message into out (size bytes): "pass", or what failed
 * first: a pair's error, "orm.png: only in B/orm.png", or the worst channel as "mask.png G:
 * rmse 0.012300, max_abs 0.039200 at (3, 7), bias +0.000100, psnr 38.20 dB: over --max-abs 0";
 * followed by " (+N more files failed)" when several did. */
void mb_compare_verdict(const mb_compare_summary *s, char *out, size_t size);

#ifdef __cplusplus
}
#endif

#endif /* MASKBAKE_COMPARE_H */
