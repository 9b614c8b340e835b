/* cli_common.c - the pieces every subcommand shares (declared in cli/cli.h): the one-line
 * error and usage-error printers, the shared getopt fallbacks and the number parsers. */
#include "cli/cli.h"

#include <sys/stat.h>

#include <errno.h>
#include <getopt.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int mb_cli_fail_to(FILE *log, const char *command, mb_result r, const mb_error *err)
{
    fprintf(log ? log : stderr, "maskbake %s: %s\n", command, err && err->message[0] ? err->message : mb_result_string(r));
    return mb_result_exit_code(r);
}

void mb_cli_load_warning(void *command, const char *message)
{
    fprintf(stderr, "maskbake %s: warning: %s\n", (const char *)command, message);
}

int mb_cli_fail(const char *command, mb_result r, const mb_error *err)
{
    return mb_cli_fail_to(stderr, command, r, err);
}

static int usage_error(FILE *log, const char *command, const char *fmt, va_list ap)
{
    /* One fprintf for the line: jobs of a batch share no log, but a log shared with other
     * writers (stderr) then gets the line whole. */
    char text[2048];
    vsnprintf(text, sizeof text, fmt, ap);
    fprintf(log ? log : stderr, "maskbake %s: %s (see 'maskbake %s --help')\n", command, text, command);
    return 2;
}

int mb_cli_usage_error_to(FILE *log, const char *command, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int code = usage_error(log, command, fmt, ap);
    va_end(ap);
    return code;
}

int mb_cli_usage_error(const char *command, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int code = usage_error(stderr, command, fmt, ap);
    va_end(ap);
    return code;
}

int mb_cli_option_default(const char *command, int c, char **argv, void (*print_help)(void))
{
    if (c == 'h') {
        print_help();
        return 0;
    }
    if (c == ':')
        return mb_cli_usage_error(command, "option '%s' needs a value", argv[optind - 1]);
    return mb_cli_usage_error(command, "unknown option '%s'", argv[optind - 1]);
}

int mb_cli_parse_int(const char *text, long min, long max, long *out)
{
    char *end = NULL;
    errno = 0;
    long v = strtol(text, &end, 10);
    if (errno || end == text || *end || v < min || v > max)
        return 0;
    *out = v;
    return 1;
}

int mb_cli_parse_double(const char *text, double *out)
{
    char *end = NULL;
    errno = 0;
    double v = strtod(text, &end);
    if (errno || end == text || *end || !isfinite(v))
        return 0;
    *out = v;
    return 1;
}

int mb_cli_parse_compare_limit(const char *option, const char *text, mb_compare_limits *limits, mb_error *err)
{
    double *value = NULL;
    int *given = NULL, may_be_negative = 0;
    if (!strcmp(option, "--max-rmse"))
        value = &limits->max_rmse, given = &limits->has_max_rmse;
    else if (!strcmp(option, "--max-abs"))
        value = &limits->max_abs, given = &limits->has_max_abs;
    else if (!strcmp(option, "--psnr-min"))
        value = &limits->psnr_min, given = &limits->has_psnr_min, may_be_negative = 1;
    else if (!strcmp(option, "--max-bias"))
        value = &limits->max_bias, given = &limits->has_max_bias;
    else {
        mb_error_set(err, MB_ERR_USAGE, "%s: not a compare limit", option);
        return 1;
    }
    if (!text || !mb_cli_parse_double(text, value) || (!may_be_negative && *value < 0)) {
        mb_error_set(err, MB_ERR_USAGE, "%s: '%s' is not a number%s", option, text ? text : "",
                     may_be_negative ? "" : " >= 0");
        return 1;
    }
    *given = 1;
    return 0;
}

int mb_cli_is_file(const char *path)
{
    struct stat st;
    return path && stat(path, &st) == 0 && S_ISREG(st.st_mode);
}
