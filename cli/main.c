/* maskbake: the command-line front end. Dispatches to one file per subcommand. */
#include "cli/cli.h"
#include "cli/stop.h"

#include <errno.h>
#include <getopt.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const struct {
    const char *name;
    int (*run)(int argc, char **argv);
    int stops;           /* writes an output set: a stop signal ends it cleanly (cli/stop.h) */
    const char *summary;
} commands[] = {
    {"bake", mb_cmd_bake, 1, "bake AO and derived channels from a high poly into mask, ORM, normal and detail maps"},
    {"plan", mb_cmd_plan, 0, "print the passes a bake would run, which channels need them, and their rays"},
    {"merge", mb_cmd_merge, 1, "assemble the parts of a sharded bake (bake --shard K/N) into its outputs"},
    {"pack", mb_cmd_pack, 0, "pack grayscale images or constants into a mask, detail or ORM map"},
    {"info", mb_cmd_info, 0, "print facts about a mesh file (counts, bounds, attributes, defects)"},
    {"batch", mb_cmd_batch, 1, "run the bake jobs of a manifest, N at a time, skipping up-to-date ones"},
    {"compare", mb_cmd_compare, 0, "compare two images or output folders per channel (regression bakes)"},
    {"preview", mb_cmd_preview, 0, "draw a bake's maps, coverage and misses as one labelled sheet (preview.png)"},
    {"report", mb_cmd_report, 0, "write report.html for a bake's folder: figures, sheet, 3D view (opens offline)"},
};

static void print_usage(FILE *f)
{
    fprintf(f, "usage: maskbake <command> [options]\n\ncommands:\n");
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; ++i)
        fprintf(f, "  %-8s %s\n", commands[i].name, commands[i].summary);
    fprintf(f, "\n'maskbake <command> --help' documents every option of a command.\n"
               "exit codes: 0 ok, 1 work failed, 2 usage error, 3 invalid input, 4 output not written\n");
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        print_usage(stderr);
        return 2;
    }
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
        print_usage(stdout);
        return 0;
    }
    if (!strcmp(argv[1], "--version")) {
        printf("maskbake %s\n", MB_VERSION_STRING);
        return 0;
    }
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; ++i)
        if (!strcmp(argv[1], commands[i].name)) {
            if (commands[i].stops)
                mb_stop_install();
            return commands[i].run(argc - 1, argv + 1);
        }
    fprintf(stderr, "maskbake: unknown command '%s' (see 'maskbake --help')\n", argv[1]);
    return 2;
}
