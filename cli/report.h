/* report.h - report.json of `maskbake bake`: what was baked, with which resolved settings, how
 * long each step took and how many rays it cost (CLI only; written through jansson).
 *
 * The report is assembled section by section (one function each, in a table in report.c), so a
 * new pass or stage adds its figures by adding one function.
 */
#ifndef MB_CLI_REPORT_H
#define MB_CLI_REPORT_H

#include "maskbake.h"
#include "pack/outputs.h"

/* One texture set of a --per-material or --udim bake: its material, tile, counts and files. */
typedef struct mb_report_material {
    size_t index;                   /* in the low poly's materials */
    const char *name;               /* the material's name, or NULL for a set of every material */
    int udim;                       /* its UDIM tile, or 0 */
    const mb_bake_stats *stats;     /* its bake's counts and resolved distances */
    const char *const *outputs;     /* its files, output_count of them */
    int output_count;
} mb_report_material;
#include <jansson.h>

typedef struct mb_report {
    const mb_bake_stats *stats;     /* resolved options and counts of the bake */
    const mb_bake_options *options; /* as passed to mb_bake (floor) */
    const mb_bake_result *result;   /* the planes (adaptive rays per texel), or NULL */
    const mb_channel_sources *channels; /* every layout channel's source */
    const mb_output *images;        /* the packed images written, image_count of them */
    int image_count;
    double base_smoothness;         /* < 0: not given */
    mb_normal_convention normal_convention;
    double max_miss;
    const char *const *notes;       /* things the user was told on stderr, note_count of them */
    int note_count;
    const char *const *input_warnings; /* the loaders' warnings about the input files, as said on
                                       stderr (mb_load_options.warning) */
    int input_warning_count;
    const char *low, *high, *cage;  /* input paths (cage, high may be NULL) */
    const char *const *outputs;     /* output paths written, output_count of them */
    int output_count;
    const mb_report_material *materials; /* --per-material, --udim: one per texture set, else NULL;
                                       the counts above are then their sums */
    int material_count;
    int tiles;                      /* --udim: the sets are listed as "tiles", not "materials" */
    double seconds_load, seconds_write, seconds_total;
    uint64_t peak_rss_bytes;
    const mb_bake_plan *plan;       /* the passes' needed_by, or NULL: passes[].needed_by left out */
    const char *const *id_names;    /* the id map's region names (the high poly's materials), or NULL */
    const json_t *groups;           /* --groups name: the "groups" section (cli/bake_groups.h), or NULL */
    int id_name_count;
} mb_report;

/* "mask.png:G orm.png:R" into text (n bytes): every slot of the outputs whose source reads one
 * of signals; each also appended to list (a JSON array, may be NULL). */
void mb_report_slots_reading(const mb_output *outputs, int output_count, const mb_channel_sources *channels,
                             mb_signal_set signals, char *text, size_t n, json_t *list);

/* Lines said to the user that the report lists (mb_report.input_warnings); zero-initialised is
 * empty, mb_report_lines_free releases it. */
typedef struct mb_report_lines {
    char **items;
    int count;
} mb_report_lines;

/* Appends a copy of line; out of memory, the line is left out of the report (it was said). */
void mb_report_lines_add(mb_report_lines *lines, const char *line);

void mb_report_lines_free(mb_report_lines *lines);

/* Writes the report as JSON to path, atomically (temporary name, then rename).
 * MB_ERR_OUTPUT when it cannot be written. */
mb_result mb_report_write(const char *path, const mb_report *report, mb_error *err);

#endif
