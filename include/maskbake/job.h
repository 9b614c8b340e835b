/* maskbake/job.h - a whole bake into a folder in one call (job/): the inputs checked, the
 * meshes loaded, one texture set per material or UDIM tile when asked, bake groups, the miss
 * policy and its warnings, the output guard, every file staged in one output set (images,
 * EXR masks, the glTF, preview, report.json, report.html, the stamp) and committed once.
 * `maskbake bake` and every job of `maskbake batch` are this call; the command only parses its
 * flags and job file into mb_job_options and maps the result to an exit code.
 *
 * Conventions as in maskbake.h: zero-initialised options are the defaults, one mb_result, the
 * caller owns every pointer it passes (borrowed for the call) and frees the result with
 * mb_job_result_free. Nothing is written to stdout or stderr: notes and warnings go to the log
 * callback, progress to bake.progress. Messages name settings by the caller's spellings
 * (origins, option_name), by default the job file's key names ("high", "max_miss").
 */
#ifndef MASKBAKE_JOB_H
#define MASKBAKE_JOB_H

#include "maskbake.h"
#include "maskbake/output.h"
#include "maskbake/outputs.h"

#ifdef __cplusplus
extern "C" {
#endif

/* What a log line is. */
typedef enum mb_job_message {
    MB_JOB_NOTE = 0, /* something the user should know: said once, listed in report.json */
    MB_JOB_WARNING   /* a bake that ran but may not be what was meant, or an input's flaw */
} mb_job_message;

/* A mesh or folder path and where the caller got it from, for messages ("--high",
 * "job.json: high"); origin NULL: the job key ("low", "high", "cage", "out"). */
typedef struct mb_job_path {
    const char *path;
    const char *origin;
} mb_job_path;

/* Bake groups (mb_bake_grouped). */
typedef enum mb_job_groups {
    MB_JOB_GROUPS_NONE = 0, /* one bake of the whole low poly */
    MB_JOB_GROUPS_NAME      /* low and high parts matched by name (mesh/parts.c, mb_parts_match) */
} mb_job_groups;

/* A sharded bake's parts standing in for the bake (`maskbake merge`): check sees the identity
 * the run took of the inputs (may be NULL), merge fills *res as mb_bake would, lo/hi are the low
 * and high polys' boxes the parts recorded (for the miss message). */
typedef struct mb_job_parts {
    mb_result (*check)(void *user, const struct json_t *identity, mb_error *err);
    mb_result (*merge)(void *user, mb_progress_fn progress, void *progress_user, mb_bake_result *res,
                       mb_error *err);
    void *user;
    double lo[2][3], hi[2][3];
} mb_job_parts;

/* A shard's part written instead of the outputs (bake.shard_count > 0): write stages it in set
 * (committed by the run); lo/hi are the low and high polys' boxes, identity the stamp the run
 * has (mb_job_options.stamp or the one it took; may be NULL). */
typedef struct mb_job_part_writer {
    mb_result (*write)(void *user, const mb_bake_result *res, const double lo[2][3], const double hi[2][3],
                       const struct json_t *identity, mb_output_set *set, mb_error *err);
    void *user;
} mb_job_part_writer;

/* A bake job. Zero means defaults; every pointer is borrowed for the call. */
typedef struct mb_job_options {
    mb_job_path low, high, cage; /* low required; high when the outputs' sources read it; cage optional */
    mb_job_path out;             /* the output folder (created with its parents; required) */
    mb_bake_options bake;        /* sizes, samples, distances, seed, threads, progress, cancel */
    double max_miss;             /* fraction of covered texels that may miss the high poly; 0: 0.5 */
    int max_miss_given;          /* max_miss holds even when 0 */
    int uv_set;                  /* the low poly's and cage's UV set baked onto (TEXCOORD_N) */
    const char *material;        /* bake only this low-poly material (a name or an index); NULL: all */
    int per_material;            /* one texture set per low-poly material with triangles */
    int udim;                    /* one texture set per UDIM tile the UVs use */
    const char *udim_name;       /* a tile's part of its file names (mb_udim_name); NULL: ".<UDIM>" */
    mb_job_groups groups;
    mb_ao_scope ao_scope;        /* with groups */
    const char *low_suffixes, *high_suffixes, *group_pairs; /* mb_part_match_options; NULL: defaults */
    double base_smoothness;      /* report.json's; base_smoothness_given says it was set */
    int base_smoothness_given;
    mb_normal_convention normal_convention;
    const mb_channel_sources *channels;  /* every layout channel's source; NULL: the defaults */
    const char *const *channel_origins;  /* MB_CH_COUNT spellings of where each came from; NULL entries
                                            (or NULL): "channels.NAME" */
    const mb_output *outputs;    /* the images to write (their name is the file name in out) */
    int output_count;
    const char *const *output_origins;   /* output_count spellings; NULL: "outputs[I]" */
    int gltf_output_count;       /* outputs the glTF may point at (the first ones); 0: all */
    int gltf, glb;               /* write model.gltf + model.bin, or model.glb with glb */
    int channels_exr;            /* coverage.exr and miss.exr (and the adaptive AO's planes) per set */
    int preview, report_html;    /* preview.png; report.html (and preview.png) */
    int force;                   /* replace files in out that maskbake did not write */
    const char *force_hint;      /* what the guard's refusals tell the user to do ("use --force");
                                    NULL: "set force" */
    const struct json_t *stamp;  /* committed as out/stamp.json with the outputs; NULL: ... */
    const char *identity_settings; /* ... the identity is taken of these settings' canonical text
                                      after the guard (mb_identity_compute) and committed as the
                                      stamp; both NULL: no stamp (a stale one is removed) */
    double start_seconds;        /* mb_seconds_now() when the caller's run began (report.json's
                                    total); 0: this call */
    void (*log)(void *user, mb_job_message kind, const char *text); /* NULL: nothing said */
    void (*option_name)(void *user, const char *key, char *out, size_t size); /* a setting's spelling
                                    in advice (key "ray_front" -> "--ray-front"); NULL: the key */
    void (*stop_reason)(void *user, char *out, size_t size); /* what stopped a cancelled run, said in
                                    its error (" by signal 15"); NULL: nothing */
    void *user;                  /* of log, option_name and stop_reason */
    const mb_mesh *high_mesh;    /* the high poly high.path names, already loaded (a batch's shared one) */
    const mb_high_scene *high_scene; /* its scene for these options, traced instead of building one */
    const mb_job_parts *parts;   /* a sharded bake's parts in place of the bake, or NULL */
    mb_job_part_writer part_writer; /* with bake.shard_count: writes the part */
} mb_job_options;

/* What a run did. */
typedef struct mb_job_result {
    mb_bake_stats stats;         /* the texture sets' counts and work summed (the first set's settings) */
    int set_count;               /* texture sets baked */
    double seconds;              /* from start_seconds to the commit */
    char **files;                /* every file committed into out, in commit order (owned; a shard's
                                    part: none listed, the part writer names its own) */
    size_t file_count;
} mb_job_result;

/* Runs the bake o describes into o->out (the folder and its parents are created; on a failure
 * the folder is as it was and the folders made are removed). Returns MB_OK with *res filled,
 * or the failure (usage, input, output, failed: cancelled, too many misses, nothing covered)
 * with one line in err naming the file or setting. Thread-safe for distinct folders. */
mb_result mb_job_run(const mb_job_options *o, mb_job_result *res, mb_error *err);

/* Every input o names can be read (meshes) or has a readable image header (the images of every
 * given source), named with its origin: MB_ERR_INPUT; with needs_high and no high poly,
 * MB_ERR_USAGE. mb_job_run checks this first; a command that only plans calls it alone. */
mb_result mb_job_check_inputs(const mb_job_options *o, int needs_high, mb_error *err);

/* The identity of o's inputs (o->outputs' and o->channels' images included) and of settings
 * (the settings' canonical text; build 0: this build's) into *stamp, the stamp JSON the caller
 * owns (mb_stamp_identity_json). Hashes come from digests when they hold them (may be NULL).
 * MB_ERR_INPUT naming an input that cannot be read. */
mb_result mb_job_identity(const mb_job_options *o, const char *settings, mb_file_digests *digests, uint64_t build,
                          struct json_t **stamp, mb_error *err);

/* The bake groups o would bake (o->groups, its suffixes and pairs) of low and high as the
 * "groups" JSON of report.json into *groups (the caller owns it): the groups with their parts
 * and triangles, and the high parts in no group (said as a warning through o->log). */
mb_result mb_job_groups_plan(const mb_job_options *o, const mb_mesh *low, const mb_mesh *high,
                             struct json_t **groups, mb_error *err);

/* Creates dir and its missing parents (mkdir -p) and checks it is a writable folder:
 * MB_ERR_OUTPUT naming the component that is not a folder or cannot be made. *created (may be
 * NULL) gets the length of the shortest prefix of dir made here (0: none). */
mb_result mb_job_out_dir_create(const char *dir, size_t *created, mb_error *err);

/* Releases what mb_job_run put in res and zeroes it. Safe on a zeroed result. */
void mb_job_result_free(mb_job_result *res);

#ifdef __cplusplus
}
#endif

#endif /* MASKBAKE_JOB_H */
