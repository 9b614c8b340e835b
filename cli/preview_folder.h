/* preview_folder.h - the flags and operand `maskbake preview DIR` and `maskbake report DIR`
 * share; the folder's sheet is the library's (maskbake/report.h, mb_preview_folder). */
#ifndef MB_CLI_PREVIEW_FOLDER_H
#define MB_CLI_PREVIEW_FOLDER_H

#include "maskbake/report.h"

#include <limits.h>

/* The flags `maskbake preview` and `maskbake report` share, as getopt_long values; a command's
 * own flags start at MB_PREVIEW_FLAG_OWN. */
enum { MB_PREVIEW_FLAG_OUT = 256, MB_PREVIEW_FLAG_TILE, MB_PREVIEW_FLAG_LOW, MB_PREVIEW_FLAG_FORCE, MB_PREVIEW_FLAG_OWN };

typedef struct mb_preview_folder_flags {
    const char *out, *low;        /* --out, --low; NULL when not given */
    long tile;                    /* --tile; set MB_PREVIEW_DEFAULT_TILE first */
    int force;                    /* --force */
} mb_preview_folder_flags;

/* Applies getopt_long's value c (with arg) when it is one of the shared flags: returns 1 when
 * it was (*code set to 2 after printing the usage error for a bad --tile), 0 when it is not. */
int mb_preview_folder_flag(const char *command, int c, const char *arg, mb_preview_folder_flags *flags, int *code);

/* The operand of `maskbake preview` and `maskbake report`: exactly one argument from first on,
 * an existing folder, and low (--low, may be NULL) an existing file. Returns 0 with *dir set,
 * else prints the one-line error and returns the exit code (2 usage, 3 input). */
int mb_preview_folder_operand(const char *command, int argc, char **argv, int first, const char *low,
                              const char **dir);

#endif
