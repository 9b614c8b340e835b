/* preview_folder.c - the flags and operand `maskbake preview` and `maskbake report` share
 * (cli/preview_folder.h); the sheet itself is the library's (mb_preview_folder). */
#include "cli/preview_folder.h"

#include "cli/cli.h"

#include <errno.h>
#include <stdio.h>
#include <sys/stat.h>

int mb_preview_folder_operand(const char *command, int argc, char **argv, int first, const char *low,
                              const char **dir)
{
    if (argc - first != 1)
        return mb_cli_usage_error(command, "needs one output folder of 'maskbake bake' (%d arguments given)",
                                  argc - first);
    *dir = argv[first];
    mb_error err = {{0}};
    struct stat st;
    if (stat(*dir, &st) != 0 || !S_ISDIR(st.st_mode))
        mb_error_set(&err, MB_ERR_INPUT, "%s: %s", *dir, errno == ENOENT ? "no such folder" : "not a folder");
    else if (low && !mb_cli_is_file(low))
        mb_error_set(&err, MB_ERR_INPUT, "%s: no such mesh (--low)", low);
    else
        return 0;
    return mb_cli_fail(command, MB_ERR_INPUT, &err);
}

int mb_preview_folder_flag(const char *command, int c, const char *arg, mb_preview_folder_flags *flags, int *code)
{
    switch (c) {
    case MB_PREVIEW_FLAG_OUT: flags->out = arg; return 1;
    case MB_PREVIEW_FLAG_LOW: flags->low = arg; return 1;
    case MB_PREVIEW_FLAG_FORCE: flags->force = 1; return 1;
    case MB_PREVIEW_FLAG_TILE:
        if (!mb_cli_parse_int(arg, MB_PREVIEW_MIN_TILE, MB_PREVIEW_MAX_TILE, &flags->tile))
            *code = mb_cli_usage_error(command, "--tile: '%s' is not a whole number in %d..%d", arg,
                                       MB_PREVIEW_MIN_TILE, MB_PREVIEW_MAX_TILE);
        return 1;
    default: return 0;
    }
}
