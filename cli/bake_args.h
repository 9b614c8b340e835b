/* bake_args.h - the settings of `maskbake bake` and `maskbake plan`, from command-line flags and
 * job files alike (cli/bake_args.c, cli/job.c).
 *
 * One option table (bake_args.c) names every setting once: its flag (--ao-distance), its job
 * key (the flag with underscores, ao_distance; channel sources under "channels"), its type and
 * where it goes. The CLI parser, the job parser and --help all read that table, so a new option
 * is one table line. Precedence: defaults, then the job file, then the flags.
 */
#ifndef MB_CLI_BAKE_ARGS_H
#define MB_CLI_BAKE_ARGS_H

#include "cli/progress.h"
#include "maskbake/outputs.h"

#include <jansson.h>

#define BAKE_MAX_OUTPUTS 32
#define BAKE_ORIGIN_MAX 96
#define BAKE_NAME_MAX 128
#define BAKE_TEXT_MAX 2048

enum { BAKE_CMD_BAKE = 1, BAKE_CMD_PLAN = 2 };

/* --quality presets (0: none given). */
enum { BAKE_QUALITY_NONE = 0, BAKE_QUALITY_DRAFT, BAKE_QUALITY_PRODUCTION, BAKE_QUALITY_REFERENCE };

/* An input path and where it was set ("--high" or "job.json: high"), for messages. */
typedef struct bake_path {
    char *path;
    char origin[BAKE_ORIGIN_MAX];
} bake_path;

typedef struct bake_args {
    int command;                    /* BAKE_CMD_BAKE or BAKE_CMD_PLAN */
    const char *command_name;       /* "bake" or "plan" */
    bake_path low, high, cage, out;
    char *job;                      /* --job path, or NULL */
    char *job_dir;                  /* the folder relative job paths resolve against, or NULL */
    mb_bake_options opts;           /* sizes, samples, distances, seed, threads, tiles, floor */
    double max_miss;                /* fraction of covered texels that may miss: 0.5 */
    int quality;                    /* BAKE_QUALITY_*: a sampling preset, 0 = none */
    int argc;                       /* the command line these settings came from (a shard part */
    char **argv;                    /* stores it for maskbake merge), or 0/NULL for a batch job */
    int uv_set;                     /* the low poly's and cage's UV set baked onto (TEXCOORD_N) */
    char material[BAKE_NAME_MAX];   /* --material: bake only this low-poly material; "" = all */
    int per_material;               /* --per-material: one texture set per low-poly material */
    int groups;                     /* --groups: an mb_job_groups (maskbake/job.h) */
    int ao_scope;                   /* --ao-scope: an mb_ao_scope */
    char low_suffixes[BAKE_NAME_MAX], high_suffixes[BAKE_NAME_MAX]; /* "": the defaults */
    char group_pairs[BAKE_TEXT_MAX]; /* --group-pairs LOW=HIGH,...; "": none */
    int udim;                       /* --udim: one texture set per UDIM tile (maskbake.h, bake/udim.c) */
    char udim_name[BAKE_NAME_MAX];  /* --udim-name: a tile's part of its file names, "" = ".<UDIM>" */
    double base_smoothness;         /* < 0: not given */
    mb_normal_convention normal_convention;
    int channels_exr, glb, quiet, no_dither, depth, json, force;
    int png_compression;  /* 1..9, 0 = the default (6) */
    int skip_unchanged;             /* --skip-unchanged: a matching DIR/stamp.json means nothing to do */
    int preview, report_html;       /* --preview: preview.png; --report-html: report.html (and preview.png) */
    mb_progress_mode progress;

    mb_channel_sources channels;
    char channel_origin[MB_CH_COUNT][BAKE_ORIGIN_MAX];

    int outputs_given;              /* --outputs or the job's outputs replaced the default list */
    int output_count;
    mb_output outputs[BAKE_MAX_OUTPUTS];
    char output_origin[BAKE_MAX_OUTPUTS][BAKE_ORIGIN_MAX];
    int want_gltf;                  /* "gltf" is among the outputs */
    char extra_layouts[BAKE_MAX_OUTPUTS][32]; /* --layout: built-in maps added to the list */
    int extra_layout_count;
    int exr_first;                  /* index of the first --channels-exr output, or output_count */

    /* Where the run's messages go (errors, warnings, notes; progress unless progress_stream):
     * stderr, or a batch job's OUT/bake.log. Never NULL after bake_args_parse. */
    FILE *log;
    /* A batch's shared --progress=json stream and this job's name in it, or NULL. */
    mb_progress_stream *progress_stream;
    const char *progress_job;
    /* The outputs' stamp (cli/stamp.h), committed as OUT/stamp.json with them: the old one is
     * removed just before they move into place, the new one moved in after. NULL: none. */
    const json_t *stamp;
    /* mb_bake_job_run takes the stamp itself, just after the output guard, whose reads of the
     * OBJ inputs hash them on the way (a bake without --skip-unchanged: nothing to skip). */
    int stamp_after_guard;
} bake_args;

/* Parses argv (argv[0] is the subcommand) into *a: the job file first when --job is given,
 * then every flag on top; a->opts then asks for exactly the signals the outputs' sources read
 * (bake_args_bake_options). Returns 0 to go on, -1 after printing --help, or an exit code
 * after printing the error (2 usage, 3 a bad job file or input); *a is released unless 0. */
int bake_args_parse(int argc, char **argv, int command, bake_args *a);

/* bake_args_parse with its messages written to log (NULL: stderr), which becomes a->log. */
int bake_args_parse_to(FILE *log, int argc, char **argv, int command, bake_args *a);

/* Releases everything bake_args_parse allocated. */
void bake_args_free(bake_args *a);

/* The bake options of these settings for exactly `signals` (signals_given set), with the base
 * smoothness and normal convention; opts may be &a->opts. */
void bake_args_bake_options(const bake_args *a, mb_signal_set signals, mb_bake_options *opts);

/* Every input the settings name exists (meshes) or has a readable image header (images of
 * every given source), reported with the flag or job key that gave it: MB_ERR_INPUT. With
 * needs_high and no high poly given, MB_ERR_USAGE (mb_job_check_inputs). */
mb_result bake_args_check_inputs(const bake_args *a, int needs_high, mb_error *err);

/* Whether the command writes image files through the OpenImageIO module (a bake with outputs):
 * the bake starts loading it early (mb_image_module_load_start) and waits for it before its
 * work. */
int bake_args_writes_images(const bake_args *a);

/* Prints the --help text of the command, generated from the option table, to f. */
void bake_args_usage(int command, FILE *f);

/* The job side (cli/job.c): applies the job file at path to *a. Exit code as above, 0 on
 * success, the error printed. */
int bake_job_apply(const char *path, bake_args *a);

/* ---- used by cli/job.c */

typedef struct bake_option bake_option;

/* The option whose job key is key (top level, or under "channels" when in_channels), or NULL.
 * A job serves bake and plan alike, so every job key is accepted by both. */
const bake_option *bake_option_for_key(const char *key, int in_channels);

/* Job keys of the top level (in_channels 0) or of "channels", NULL-terminated, for hints. */
const char *const *bake_job_keys(int in_channels);

/* Applies a job value (its type checked against the option's) to *a. base_dir resolves
 * relative paths; origin names the key in messages. Returns 0, or fills why and returns -1. */
int bake_option_apply_json(const bake_option *o, bake_args *a, const json_t *value, const char *base_dir,
                           const char *origin, char *why, size_t why_size);

/* Parses an output object of a job ({"layout", "file", "format", "depth", "size", "channels"})
 * or a built-in output name into the next output slot. origin is its key path. */
int bake_args_add_output_json(bake_args *a, const json_t *value, const char *base_dir, const char *origin,
                              char *why, size_t why_size);

/* Starts a fresh output list (the first list given replaces the defaults; a later one, from the
 * flags over a job, replaces the earlier one). */
void bake_args_reset_outputs(bake_args *a);

#endif
