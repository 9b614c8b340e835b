/* job_internal.h - the pieces of a bake job (maskbake/job.h) its files share: the options
 * resolved once, the caller's spellings of settings in messages, and the bake groups. */
#ifndef MB_JOB_INTERNAL_H
#define MB_JOB_INTERNAL_H

#include "maskbake/job.h"

#include <jansson.h>
#include <stddef.h>

#define JOB_NAME_MAX 128   /* a material's or a tile's part of a file name */
#define JOB_MAX_OUTPUTS 32 /* images a job writes per texture set */

/* A setting named in a message: the text between two of these is a job key ("ray_front") that
 * job_spell turns into the caller's spelling (mb_job_options.option_name, "--ray-front"). A
 * byte no path or name a message quotes would hold. */
#define OPT(key) "\x1f" key "\x1f"

/* *a = *o with the defaults filled in (max_miss, empty strings for NULL, the default channel
 * sources in *channels, gltf_output_count, start_seconds) and the outputs copied into outputs
 * (JOB_MAX_OUTPUTS), so the run may point them at staged files. MB_ERR_USAGE for what the
 * options cannot mean (too many outputs, no low poly or out folder). */
mb_result job_resolve(const mb_job_options *o, mb_job_options *a, mb_output *outputs, mb_channel_sources *channels,
                      mb_error *err);

/* text with every OPT(key) in the caller's spelling, into out (size bytes, truncated). */
void job_spell(const mb_job_options *a, const char *text, char *out, size_t size);

/* Says text (its OPT keys spelled) through the caller's log, when there is one. */
void job_say(const mb_job_options *a, mb_job_message kind, const char *text);

/* Parses a whole decimal number in 0..max into *out; 0 when text is anything else. */
int job_parse_index(const char *text, long max, long *out);

/* ---- bake groups (job/groups.c) */

typedef struct job_groups {
    mb_part_groups match;
    mb_bake_stats *stats; /* per group, after job_groups_bake; NULL before */
} job_groups;

/* Matches a's low and high polys' parts (a's suffixes and pairs); an error names the files.
 * High parts in no group are said as a warning (they occlude only). */
mb_result job_groups_match(const mb_job_options *a, const mb_mesh *low, const mb_mesh *high, job_groups *g,
                           mb_error *err);

/* Bakes the matched groups (mb_bake_grouped with a's AO scope) into res; g->stats gets each
 * group's figures. */
mb_result job_groups_bake(const mb_job_options *a, const mb_mesh *low, const mb_mesh *high, job_groups *g,
                          mb_bake_result *res, mb_error *err);

/* The "groups" object of report.json and plan (mb_job_groups_json). NULL without memory. */
json_t *job_groups_json(const mb_job_options *a, const job_groups *g, const mb_mesh *low, const mb_mesh *high);

void job_groups_free(job_groups *g);

#endif
