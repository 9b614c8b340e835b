/* cli.h - pieces every `maskbake` subcommand shares (front end only: no baking logic here). */
#ifndef MB_CLI_H
#define MB_CLI_H

#include "maskbake.h"
#include "maskbake/compare.h"

#include <stdio.h>

/* Subcommands: each returns the process exit code (0 ok, 1 failed, 2 usage, 3 input, 4 output). */
int mb_cmd_info(int argc, char **argv);
int mb_cmd_bake(int argc, char **argv);
int mb_cmd_pack(int argc, char **argv);
int mb_cmd_compare(int argc, char **argv);
int mb_cmd_batch(int argc, char **argv);
int mb_cmd_plan(int argc, char **argv);
int mb_cmd_preview(int argc, char **argv);
int mb_cmd_merge(int argc, char **argv);
int mb_cmd_report(int argc, char **argv);

/* What the library's output guard tells a user to do about a file maskbake did not write. */
#define MB_CLI_FORCE_HINT "use --force"

/* Prints "maskbake <command>: <message>" on stderr and returns the exit code for r. */
int mb_cli_fail(const char *command, mb_result r, const mb_error *err);

/* A loader's warning (mb_load_options.warning) on stderr as "maskbake COMMAND: warning: ...";
 * user is the command's name. */
void mb_cli_load_warning(void *command, const char *message);

/* mb_cli_fail writing to log (a batch job's OUT/bake.log); NULL is stderr. */
int mb_cli_fail_to(FILE *log, const char *command, mb_result r, const mb_error *err);

/* Prints a usage error ("maskbake <command>: <printf message>" plus a --help hint) and returns 2. */
int mb_cli_usage_error(const char *command, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* mb_cli_usage_error writing to log; NULL is stderr. */
int mb_cli_usage_error_to(FILE *log, const char *command, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* The getopt_long cases every subcommand shares (optstring ":h"): 'h' prints the help and
 * returns 0; ':' (a missing value) and any other unknown option print a usage error and
 * return 2. Use it as the `default:` of the option switch. */
int mb_cli_option_default(const char *command, int c, char **argv, void (*print_help)(void));

/* Parses a whole decimal number / real number; returns 0 on junk, trailing text or overflow. */
int mb_cli_parse_int(const char *text, long min, long max, long *out);
int mb_cli_parse_double(const char *text, double *out);

/* Parses a limit option's value ("--max-rmse", "--max-abs", "--psnr-min", "--max-bias": the
 * option name as given) into limits. Returns 0, or fills err (MB_ERR_USAGE: not a number, or
 * negative where that is meaningless; an unknown option name) and returns 1. */
int mb_cli_parse_compare_limit(const char *option, const char *text, mb_compare_limits *limits, mb_error *err);

/* 1 when path names an existing regular file (symlinks followed). */
int mb_cli_is_file(const char *path);

#endif
