/* cmd_batch.c - `maskbake batch MANIFEST [-j N]`: runs the bake jobs a manifest lists
 * ({"jobs": [path or inline job object, ...]}), N at a time, each in a thread of this process
 * with cores / N threads, its messages in OUT/bake.log. A job whose stamp (cli/stamp.h)
 * matches is skipped as cached. High polys and their scenes are shared through a bounded cache
 * (cli/scene_cache.h). With --golden DIR, each baked or cached job's output folder is compared
 * with DIR/<job's golden name> (maskbake/compare.h) and a difference over the limits fails the job.
 * Writes batch.json and, with --junit, JUnit XML.
 * Exit 0 all passed, 1 any failed (or stopped by a signal), 2 usage, 3 a bad manifest. */
#define _GNU_SOURCE /* fopencookie: a job log that keeps its last line (job_log) */
#include "cli/bake_args.h"
#include "cli/bake_job.h"
#include "cli/cli.h"
#include "maskbake/compare.h"
#include "maskbake/output.h"
#include "cli/progress.h"
#include "cli/scene_cache.h"
#include "cli/stamp.h"
#include "cli/stop.h"
#include "maskbake/report.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#define CMD "batch"

/* A job's result code when its stamp matched (not an exit code bake uses). */
#define JOB_CACHED 10
/* A job's result code when it baked (or was cached) but its outputs differ from its golden. */
#define JOB_COMPARE_FAILED 11

/* The shared high polys and scenes: at most this many scenes and bytes of meshes and scenes
 * (entries in use by running jobs are kept whatever they cost). */
#define SCENE_CACHE_SLOTS 4
#define SCENE_CACHE_BYTES ((size_t)2 << 30)

enum { JOB_WAITING, JOB_RUNNING, JOB_ENDED, JOB_REPORTED };

typedef struct batch_job {
    char name[128];
    char path[PATH_MAX];   /* the job file, or for an inline job the temp file its parse reads */
    int is_inline;
    json_t *inline_job;    /* borrowed from the manifest */
    char out[PATH_MAX];    /* output folder, as the job's settings give it */
    char *resolved_out;    /* the output folder resolved (mb_path_resolve), or NULL when the job's
                              settings do not parse (it then fails when run) */
    char golden[160];      /* the folder of its golden under --golden DIR (golden_names) */
    const char *status;    /* "ok", "failed", "cached", or NULL when never run */
    double seconds;
    json_t *outputs;
    json_t *compare;       /* with --golden: the compare object of batch.json, else NULL */
    char error[1024];
    double t_start;
    int state;             /* JOB_*: written under batch_run.lock */
    int code;              /* the job's exit code, JOB_CACHED */
    pthread_t thread;
    struct batch_run *run;
} batch_job;

/* What the job threads share. */
typedef struct batch_run {
    pthread_mutex_t lock;
    pthread_cond_t ended;      /* a job's state became JOB_ENDED */
    int threads, force;
    atomic_int cancel;         /* set once the batch is stopped: running bakes stop at their next tile */
    mb_progress_stream *progress; /* --progress=json, else NULL */
    const char *golden;        /* --golden DIR, else NULL */
    mb_compare_limits limits;  /* --max-rmse ...: zero means the outputs must equal the goldens */
    int golden_missing_ok;     /* --golden-missing ok: a job without a golden folder passes */
    int golden_diff;           /* --golden-diff: difference images into OUT/compare-diff/ */
    scene_cache cache;
    uint64_t build;            /* the build's part of every job's stamp (maskbake/output.h), 0: unread */
} batch_run;

static char *folder_of(const char *path)
{
    const char *slash = strrchr(path, '/');
    return slash ? strndup(path, (size_t)(slash == path ? 1 : slash - path)) : strdup(".");
}

static void usage(FILE *f)
{
    fputs("usage: maskbake batch MANIFEST [-j N] [--junit FILE] [--summary FILE] [--force]\n"
          "                      [--shard-jobs K/N] [--progress=json|none]\n"
          "                      [--golden DIR [--max-rmse X] [--max-abs Y] [--psnr-min Z] [--max-bias B]\n"
          "                                    [--golden-missing fail|ok] [--golden-diff]]\n"
          "  MANIFEST         {\"jobs\": [...]}: each a job file path (relative to the manifest's folder)\n"
          "                   or an inline job object (relative paths against the manifest's folder)\n"
          "  -j N             jobs run at a time (1); each gets cores / N threads\n"
          "  --junit FILE     also write JUnit XML, one testcase per job\n"
          "  --summary FILE   where batch.json goes (default: next to the manifest)\n"
          "  --force          rebake jobs whose stamp matches (else they are reported cached)\n"
          "  --shard-jobs K/N run only the jobs i (0-based) with i mod N == K - 1\n"
          "  --progress=json  one JSON line on stderr per job event (start, done, failed, cached)\n"
          "                   and per progress tick of a job ({\"event\":\"progress\",\"job\":..})\n"
          "  --golden DIR     after a job bakes (or is cached), compare its output folder's images with\n"
          "                   DIR/NAME/ as `maskbake compare` does; NAME is the job's name with '[' and\n"
          "                   '#' as '_' and ']' dropped (jobs[2] -> jobs_2, ao1#3 -> ao1_3). A compare\n"
          "                   over a limit fails the job (batch.json \"compare\", JUnit <failure>)\n"
          "  --max-rmse X     per channel RMSE <= X          (with no limit given, the images must\n"
          "  --max-abs Y      largest |out - golden| <= Y     be equal: --max-abs 0)\n"
          "  --psnr-min Z     PSNR >= Z dB\n"
          "  --max-bias B     |mean(out) - mean(golden)| <= B\n"
          "  --golden-missing fail|ok  a job without DIR/NAME/ is compare status \"missing\"; it fails\n"
          "                   the job (fail, the default) or passes with a note (ok)\n"
          "  --golden-diff    write difference images to OUT/compare-diff/NAME.diff.png per job\n"
          "exit codes: 0 all jobs passed, 1 a job failed (or differs from its golden), 2 usage error,\n"
          "            3 bad manifest, 4 batch.json, index.html or the JUnit file not written\n",
          f);
}

/* Reads the manifest into jobs[]: exit 3 with the key path on any problem, else 0. */
static int read_manifest(const char *path, const char *dir, batch_job **jobs_out, size_t *count, json_t **root_out)
{
    json_error_t je;
    json_t *root = json_load_file(path, JSON_REJECT_DUPLICATES, &je);
    if (!root) {
        fprintf(stderr, "maskbake batch: %s:%d:%d: not valid JSON: %s\n", path, je.line, je.column, je.text);
        return 3;
    }
    const char *key;
    json_t *v;
    json_object_foreach(root, key, v) if (strcmp(key, "jobs")) {
        fprintf(stderr, "maskbake batch: %s: %s: unknown key (a manifest is {\"jobs\": [...]})\n", path, key);
        json_decref(root);
        return 3;
    }
    json_t *list = json_object_get(root, "jobs");
    if (!json_is_array(list) || !json_array_size(list)) {
        fprintf(stderr, "maskbake batch: %s: jobs: expected a non-empty list of job files or job objects\n", path);
        json_decref(root);
        return 3;
    }
    size_t n = json_array_size(list);
    batch_job *jobs = calloc(n, sizeof *jobs);
    const char *stem = strrchr(path, '/') ? strrchr(path, '/') + 1 : path;
    for (size_t i = 0; i < n; ++i) {
        json_t *j = json_array_get(list, i);
        batch_job *b = &jobs[i];
        if (json_is_string(j)) {
            const char *p = json_string_value(j);
            snprintf(b->path, sizeof b->path, "%s%s%s", p[0] == '/' ? "" : dir, p[0] == '/' ? "" : "/", p);
            const char *base = strrchr(p, '/') ? strrchr(p, '/') + 1 : p;
            snprintf(b->name, sizeof b->name, "%.*s", (int)(strlen(base) > 5 && !strcmp(base + strlen(base) - 5, ".json")
                                                          ? strlen(base) - 5 : strlen(base)), base);
            if (access(b->path, R_OK) != 0) {
                fprintf(stderr, "maskbake batch: %s: jobs[%zu]: %s: cannot read: %s\n", path, i, b->path,
                        strerror(errno));
                free(jobs);
                json_decref(root);
                return 3;
            }
        } else if (json_is_object(j)) {
            b->is_inline = 1;
            b->inline_job = j;
            snprintf(b->name, sizeof b->name, "jobs[%zu]", i);
            /* Named for messages ("manifest.json#jobs[2]: samples: ..."); in the manifest's
             * folder so relative paths resolve there; removed once read. */
            snprintf(b->path, sizeof b->path, "%s/%s#jobs[%zu]", dir, stem, i);
        } else {
            fprintf(stderr, "maskbake batch: %s: jobs[%zu]: expected a job file path or a job object\n", path, i);
            free(jobs);
            json_decref(root);
            return 3;
        }
        for (size_t k = 0; k < i; ++k)
            if (!strcmp(jobs[k].name, b->name))
                snprintf(b->name, sizeof b->name, "%s#%zu", jobs[k].name, i);
    }
    *jobs_out = jobs;
    *count = n;
    *root_out = root;
    return 0;
}

/* A job's messages: each goes to OUT/bake.log once that is open (line-buffered, so the log
 * can be followed), and the last non-empty line stays in memory, so batch.json has the job's
 * one-line error even when the log cannot be written (a full disk) or never opened. */
typedef struct job_log {
    int fd;                /* OUT/bake.log, or -1 */
    int write_errno;       /* of the first write to it that failed (0: none); later ones are not tried */
    char line[1024];       /* the line being written (a longer one is cut) */
    size_t len;
    char last[1024];       /* the last complete non-empty line */
} job_log;

static ssize_t job_log_write(void *cookie, const char *buf, size_t size)
{
    job_log *l = cookie;
    for (size_t i = 0; i < size; ++i) {
        if (buf[i] != '\n') {
            if (l->len + 1 < sizeof l->line)
                l->line[l->len++] = buf[i];
        } else if (l->len) {
            memcpy(l->last, l->line, l->len);
            l->last[l->len] = 0;
            l->len = 0;
        }
    }
    for (size_t done = 0; l->fd >= 0 && !l->write_errno && done < size;) {
        const ssize_t k = write(l->fd, buf + done, size - done);
        if (k < 0 && errno == EINTR)
            continue;
        if (k <= 0)
            l->write_errno = k < 0 ? errno : EIO;
        else
            done += (size_t)k;
    }
    return (ssize_t)size; /* the memory took it all, whatever the file did */
}

/* The stream of l (fd -1: memory only until a log is opened), or NULL without memory. */
static FILE *job_log_open(job_log *l)
{
    memset(l, 0, sizeof *l);
    l->fd = -1;
    FILE *f = fopencookie(l, "w", (cookie_io_functions_t){NULL, job_log_write, NULL, NULL});
    if (f)
        setvbuf(f, NULL, _IOLBF, 0);
    return f;
}

/* The job's error from its log: the last line (an unfinished one counts) without the
 * "maskbake bake: " prefix. Flush the stream first. */
static void job_log_error(const job_log *l, char *out, size_t size)
{
    char tail[sizeof l->line];
    const char *line = l->last;
    if (l->len) {
        memcpy(tail, l->line, l->len);
        tail[l->len] = 0;
        line = tail;
    }
    snprintf(out, size, "%s", strncmp(line, "maskbake bake: ", 15) ? line : line + 15);
}

/* Whether path is a log a batch job writes: a regular file (not a symlink) of at most 1 MiB,
 * empty (a job that said nothing) or every line of which begins "maskbake ". */
static int is_job_log(const char *path)
{
    int fd = open(path, O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
    struct stat st;
    if (fd < 0)
        return 0;
    int ours = fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size <= (1 << 20);
    char *text = ours ? malloc((size_t)st.st_size + 1) : NULL;
    ours = ours && text && read(fd, text, (size_t)st.st_size) == st.st_size;
    for (off_t at = 0; ours && at < st.st_size;) {
        ours = st.st_size - at >= 9 && !memcmp(text + at, "maskbake ", 9);
        const char *nl = memchr(text + at, '\n', (size_t)(st.st_size - at));
        at = nl ? nl - text + 1 : st.st_size;
    }
    free(text);
    close(fd);
    return ours;
}

/* Opens DIR/bake.log for the job (*fd), created exclusively. A bake.log already there is
 * replaced only when it is a job's log (is_job_log) or with force; any other file, or a
 * symlink, refuses the job and stays as it is. */
static mb_result create_job_log(const char *dir, int force, int *fd, mb_error *err)
{
    char path[PATH_MAX];
    if (snprintf(path, sizeof path, "%s/bake.log", dir) >= (int)sizeof path)
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: path too long", dir);
    /* Created exclusively (mb_file_create_new: never over a file, never through a link); one in
     * the way is removed only when it is a job's log or forced, then the creation tried again. */
    mb_error create_err = {{0}};
    for (int tries = 0; (*fd = mb_file_create_new(path, &create_err)) < 0 && tries < 2; ++tries) {
        struct stat st;
        if (lstat(path, &st) != 0)
            break; /* not in the way: create_err says why it cannot be created */
        if (!force && !is_job_log(path))
            return mb_error_set(err, MB_ERR_OUTPUT, "%s: exists and is not a log maskbake wrote (its lines would "
                                "begin 'maskbake '); move it away or give --force", path);
        if (unlink(path) != 0 && errno != ENOENT)
            return mb_error_set(err, MB_ERR_OUTPUT, "%s: cannot replace: %s", path, strerror(errno));
    }
    if (*fd < 0 && err)
        *err = create_err;
    return *fd >= 0 ? MB_OK : MB_ERR_OUTPUT;
}

/* The settings' canonical text for the job's stamp: the job object (sorted keys); the flags
 * the batch adds do not change results. */
static char *settings_text(const batch_job *b)
{
    if (b->is_inline)
        return mb_stamp_settings(b->inline_job, 0, NULL);
    json_t *job = json_load_file(b->path, 0, NULL);
    char *text = mb_stamp_settings(job, 0, NULL);
    json_decref(job);
    return text;
}

/* Parses the job's settings into *a as `maskbake bake --job FILE --threads N --quiet` would, with
 * its messages on log; an inline job is first written to its temporary file (b->path, created
 * exclusively, removed once read). Returns bake_args_parse_to's code (nonzero: *a is freed). */
static int parse_job(const batch_job *b, int threads, int force, FILE *log, bake_args *a)
{
    if (b->is_inline) {
        FILE *f = fopen(b->path, "wx");
        int failed = !f || json_dumpf(b->inline_job, f, JSON_INDENT(2)) != 0;
        const int e = errno;
        if (f && fclose(f) != 0)
            failed = 1;
        if (failed) {
            fprintf(log ? log : stderr, "maskbake bake: %s: cannot write the inline job: %s\n", b->path,
                    f ? strerror(e) : e == EEXIST ? "a file of that name is in the way" : strerror(e));
            if (f)
                remove(b->path);
            return 3;
        }
    }
    char threads_text[32];
    snprintf(threads_text, sizeof threads_text, "%d", threads);
    char *argv[] = {"bake", "--job", (char *)b->path, "--threads", threads_text, "--quiet", "--progress=none",
                    force ? "--force" : NULL, NULL};
    const int code = bake_args_parse_to(log, force ? 8 : 7, argv, BAKE_CMD_BAKE, a);
    if (b->is_inline)
        remove(b->path);
    return code;
}

/* "jobs[I]" for an inline job, "jobs[I] (NAME)" for a job file: where the manifest lists it. */
static const char *job_label(const batch_job *jobs, size_t i, char *out, size_t size)
{
    if (jobs[i].is_inline)
        snprintf(out, size, "jobs[%zu]", i);
    else
        snprintf(out, size, "jobs[%zu] (%s)", i, jobs[i].name);
    return out;
}

/* Before anything runs: every job's output folder, resolved, is its own. Two jobs that write
 * one folder, or one inside another's, would take each other's stamps and files (a rebake of
 * one removing the other's), so they are exit 3 naming both. A job whose settings do not parse
 * is left to fail when it runs. */
static int check_outputs(const char *manifest, batch_job *jobs, size_t n)
{
    char *text = NULL;
    size_t size = 0;
    for (size_t i = 0; i < n; ++i) {
        batch_job *b = &jobs[i];
        FILE *sink = open_memstream(&text, &size); /* the job says it again when it runs */
        bake_args a;
        char resolved[PATH_MAX];
        if (sink && parse_job(b, 1, 0, sink, &a) == 0) {
            snprintf(b->out, sizeof b->out, "%s", a.out.path);
            if (mb_path_resolve(a.out.path, resolved))
                b->resolved_out = strdup(resolved);
            bake_args_free(&a);
        }
        if (sink)
            fclose(sink);
        free(text);
        text = NULL;
    }
    for (size_t i = 0; i < n; ++i)
        for (size_t k = 0; k < i && jobs[i].resolved_out; ++k) {
            const char *x = jobs[k].resolved_out, *y = jobs[i].resolved_out;
            if (!x)
                continue;
            const size_t xl = strlen(x), yl = strlen(y);
            char first[sizeof jobs->name + 40], second[sizeof jobs->name + 40];
            if (!strcmp(x, y)) {
                fprintf(stderr, "maskbake batch: %s: %s and %s both write %s: give each job its own out\n", manifest,
                        job_label(jobs, k, first, sizeof first), job_label(jobs, i, second, sizeof second),
                        jobs[i].out);
                return 3;
            }
            const int y_in_x = yl > xl && !strncmp(x, y, xl) && (y[xl] == '/' || !strcmp(x, "/"));
            const int x_in_y = xl > yl && !strncmp(x, y, yl) && (x[yl] == '/' || !strcmp(y, "/"));
            if (y_in_x || x_in_y) {
                const size_t inner = y_in_x ? i : k, outer = y_in_x ? k : i;
                fprintf(stderr, "maskbake batch: %s: %s writes %s, inside %s, the output folder of %s: give each job "
                        "its own out, none inside another's\n", manifest, job_label(jobs, inner, first, sizeof first),
                        jobs[inner].out, jobs[outer].out, job_label(jobs, outer, second, sizeof second));
                return 3;
            }
        }
    return 0;
}

/* mb_bake_options.cancel of every job: the batch was stopped. */
static int job_cancelled(void *user)
{
    return atomic_load(&((batch_run *)user)->cancel) != 0;
}

/* The job's result into b (the caller holds no lock): the error is message, else the last line of
 * its log (flushed). */
static void job_ended(batch_job *b, int code, const job_log *log, json_t *outputs, json_t *compare,
                      const char *message)
{
    char e[sizeof b->error] = "";
    if (message)
        snprintf(e, sizeof e, "%s", message);
    else if (code && code != JOB_CACHED)
        job_log_error(log, e, sizeof e);
    batch_run *run = b->run;
    pthread_mutex_lock(&run->lock);
    b->code = code;
    b->outputs = outputs;
    b->compare = compare;
    snprintf(b->error, sizeof b->error, "%s", code && code != JOB_CACHED ? (e[0] ? e : "failed") : "");
    b->state = JOB_ENDED;
    pthread_cond_signal(&run->ended);
    pthread_mutex_unlock(&run->lock);
}

/* Each job's golden folder name (b->golden): its name with '[' and '#' as '_' and ']' dropped
 * (inline jobs[2] is jobs_2, a second job file ao1, named ao1#3, is ao1_3), control bytes as
 * '_' and leading dots as '_' (a job file "...json" would name the folder "..", outside DIR),
 * "job" when nothing is left; a name an earlier job has (case ignored, as some file systems
 * compare) gets "_INDEX" appended, so no two jobs compare against one folder. */
static void golden_names(batch_job *jobs, size_t n)
{
    for (size_t i = 0; i < n; ++i) {
        char *out = jobs[i].golden;
        const size_t size = sizeof jobs[i].golden - 24; /* room for the "_INDEX" suffixes */
        size_t len = 0;
        int dots = 1; /* only dots so far */
        for (const char *c = jobs[i].name; *c && len + 1 < size; ++c) {
            dots = dots && *c == '.';
            if (*c != ']')
                out[len++] = *c == '[' || *c == '#' || (unsigned char)*c < 0x20 || dots ? '_' : *c;
        }
        out[len] = 0;
        if (!len)
            snprintf(out, size, "job");
        for (size_t k = 0; k < i; ++k)
            if (!strcasecmp(jobs[k].golden, out)) {
                len = strlen(out);
                snprintf(out + len, sizeof jobs[i].golden - len, "_%zu", i);
                k = (size_t)-1; /* check the new name against every earlier one again */
            }
    }
}

static json_t *finite_or_null(double v)
{
    return isfinite(v) ? json_real(v) : json_null();
}

/* Compares the job's output folder out with its golden folder: the compare object of
 * batch.json, and in message the one-line error when the job fails by it (else empty). Runs in
 * the job's thread (mb_compare_paths keeps no shared state). */
static json_t *golden_compare(const batch_job *b, const batch_run *run, const char *out, char *message, size_t size)
{
    char golden[PATH_MAX], diff[PATH_MAX], verdict[1024];
    snprintf(golden, sizeof golden, "%s/%s", run->golden, b->golden);
    snprintf(diff, sizeof diff, "%s/compare-diff", out);
    message[0] = 0;
    struct stat st;
    if (stat(golden, &st) != 0 || !S_ISDIR(st.st_mode)) {
        snprintf(verdict, sizeof verdict, "golden %.900s: no such folder%s", golden,
                 run->golden_missing_ok ? " (passes: --golden-missing ok)" : "");
        if (!run->golden_missing_ok)
            snprintf(message, size, "%s", verdict);
        return json_pack("{s:s, s:s, s:n, s:s}", "status", "missing", "golden", golden, "worst", "message", verdict);
    }
    mb_compare_summary s;
    mb_error err = {{0}};
    mb_compare_options co = {run->limits, run->golden_diff ? diff : NULL};
    mb_result r = mb_compare_paths(out, golden, &co, &s, &err);
    json_t *worst = json_null();
    int passed = 0;
    if (r != MB_OK) {
        snprintf(verdict, sizeof verdict, "%s", err.message);
    } else {
        size_t wp;
        int wc;
        mb_compare_worst(&s, &wp, &wc);
        if (wp < s.count) {
            const mb_compare_pair *pr = &s.pairs[wp];
            const mb_image_channel_diff *d = &pr->diff[wc];
            char buf[16];
            json_decref(worst);
            worst = json_pack("{s:s, s:s, s:o, s:o, s:o, s:o, s:[ii]}", "file", pr->name, "channel",
                              mb_compare_channel_name(wc, pr->channels, buf), "rmse", finite_or_null(d->rmse),
                              "max_abs", finite_or_null(d->max_abs), "psnr", finite_or_null(d->psnr), "bias",
                              finite_or_null(d->bias), "max_at", d->max_x, d->max_y);
        }
        passed = s.tally[MB_COMPARE_PASS] == s.count && s.diff_result == MB_OK;
        if (s.diff_result != MB_OK && s.tally[MB_COMPARE_PASS] == s.count)
            snprintf(verdict, sizeof verdict, "%s", s.diff_err.message);
        else
            mb_compare_verdict(&s, verdict, sizeof verdict);
        if (passed)
            snprintf(verdict, sizeof verdict, "%zu image%s within the limits", s.count, s.count == 1 ? "" : "s");
    }
    mb_compare_summary_free(&s);
    if (!passed)
        snprintf(message, size, "golden %.300s: %.700s", golden, verdict);
    return json_pack("{s:s, s:s, s:o, s:s}", "status", passed ? "passed" : "failed", "golden", golden, "worst",
                     worst, "message", verdict);
}

/* One job, in its own thread: parses it, checks its stamp, then bakes with its messages in
 * OUT/bake.log (job_log: the last line kept in memory too), the shared high poly and scene
 * when it reads one, and its stamp committed with its outputs. */
static void *run_job(void *arg)
{
    batch_job *b = arg;
    batch_run *run = b->run;
    const double t0 = mb_seconds_now();
    job_log jl;
    FILE *log = job_log_open(&jl); /* NULL only without memory: messages then go to stderr */
    bake_args a;
    int code = parse_job(b, run->threads, run->force, log, &a), cached = 0;
    if (code) {
        if (log)
            fclose(log);
        job_ended(b, code == -1 ? 2 : code, &jl, NULL, NULL, NULL);
        return NULL;
    }
    snprintf(b->out, sizeof b->out, "%s", a.out.path); /* only this thread writes it while running */
    mb_error err = {{0}};
    char *settings = settings_text(b);
    mb_result r = MB_OK;
    json_t *stamp = mb_stamp_compute(&a, settings, NULL, run->build, &r, &err);
    free(settings);
    if (!stamp) {
        code = mb_cli_fail_to(log, "bake", r, &err);
    } else if (!run->force && (r = mb_stamp_matches(a.out.path, stamp, &cached, &err)) != MB_OK) {
        code = mb_cli_fail_to(log, "bake", r, &err);
    } else if (cached) {
        code = JOB_CACHED;
    } else if ((r = mb_job_out_dir_create(a.out.path, NULL, &err)) != MB_OK ||
               (r = create_job_log(a.out.path, run->force, &jl.fd, &err)) != MB_OK) {
        code = mb_cli_fail_to(log, "bake", r, &err);
    } else {
        a.log = log;
        a.progress_stream = run->progress;
        a.progress_job = b->name;
        a.opts.cancel = job_cancelled;
        a.opts.cancel_user = run;
        a.stamp = stamp; /* committed with the outputs */
        /* The shared high poly and scene, when the plan reads the high poly. */
        mb_bake_plan plan;
        scene_cache_entry *shared = NULL;
        if (a.high.path && !a.opts.shard_count && !job_cancelled(run) &&
            mb_bake_plan_passes(NULL, &a.opts, &plan, NULL) == MB_OK && plan.needs_high)
            shared = scene_cache_acquire(&run->cache, a.high.path, &a.opts);
        /* Stopped while the shared scene was loaded or built (a load cannot be cancelled): the
         * job would only load the mesh again before its first tile. */
        code = job_cancelled(run) ? 1
                                  : mb_bake_job_run(&a, t0, shared ? scene_cache_mesh(shared) : NULL,
                                                    shared ? scene_cache_scene(shared) : NULL, NULL);
        scene_cache_release(&run->cache, shared);
    }
    json_decref(stamp);
    json_t *outputs = NULL;
    if (code == 0 || code == JOB_CACHED) {
        char report[PATH_MAX];
        snprintf(report, sizeof report, "%s/report.json", a.out.path);
        json_t *rep = json_load_file(report, 0, NULL);
        outputs = json_incref(json_object_get(rep, "outputs"));
        json_decref(rep);
    }
    json_t *compare = NULL;
    char message[sizeof b->error] = "";
    if ((code == 0 || code == JOB_CACHED) && run->golden) {
        compare = golden_compare(b, run, a.out.path, message, sizeof message);
        if (message[0]) {
            code = JOB_COMPARE_FAILED;
            if (log)
                fprintf(log, "maskbake batch: %s\n", message);
        }
    }
    bake_args_free(&a);
    if (log)
        fclose(log); /* flushes into jl */
    if (jl.fd >= 0)
        close(jl.fd);
    job_ended(b, code, &jl, outputs, compare, message[0] ? message : NULL);
    return NULL;
}

static void event(mb_progress_stream *stream, const batch_job *b, const char *what)
{
    if (!stream)
        return;
    json_t *o = json_pack("{s:s, s:s}", "event", what, "job", b->name);
    if (strcmp(what, "start"))
        json_object_set_new(o, "seconds", json_real(b->seconds));
    if (!strcmp(what, "failed"))
        json_object_set_new(o, "error", json_string(b->error));
    char *line = json_dumps(o, JSON_COMPACT);
    if (line)
        mb_progress_stream_line(stream, line);
    free(line);
    json_decref(o);
}

/* Removes what a stopped job may have left in its folder: temp files (.NAME.tmp-PID-XXXXXX,
 * core/files.c) and staging folders (.maskbake-PID-XXXXXX, cli/cmd_bake.c) of this process with
 * the files inside them. A cancelled bake removes its own; this sweeps what a failed removal
 * left. */
static void remove_temp_files(const char *dir, pid_t pid)
{
    DIR *d = opendir(dir);
    if (!d)
        return;
    char tail[32], stage[48], path[PATH_MAX];
    snprintf(tail, sizeof tail, ".tmp-%ld-", (long)pid);
    snprintf(stage, sizeof stage, ".maskbake-%ld-", (long)pid);
    struct dirent *e;
    while ((e = readdir(d))) {
        size_t n = strlen(e->d_name), t = strlen(tail);
        if (snprintf(path, sizeof path, "%s/%s", dir, e->d_name) >= (int)sizeof path)
            continue;
        if (n > t && strstr(e->d_name, tail) && e->d_name[0] == '.')
            remove(path);
        else if (!strncmp(e->d_name, stage, strlen(stage))) {
            remove_temp_files(path, pid); /* the staged files are NAME.tmp-PID or final names */
            DIR *sd = opendir(path);
            struct dirent *f;
            char inner[PATH_MAX];
            while (sd && (f = readdir(sd)))
                if (strcmp(f->d_name, ".") && strcmp(f->d_name, "..") &&
                    snprintf(inner, sizeof inner, "%s/%s", path, f->d_name) < (int)sizeof inner)
                    remove(inner);
            if (sd)
                closedir(sd);
            rmdir(path);
        }
    }
    closedir(d);
}

/* The job's end: a JSON event with --progress=json, else a line on stdout. */
static void report_job(const batch_job *b, mb_progress_stream *stream)
{
    event(stream, b, strcmp(b->status, "ok") ? b->status : "done");
    if (!stream)
        printf("maskbake batch: %-24s %-6s %7.2f s%s%s\n", b->name, b->status, b->seconds, b->error[0] ? "  " : "",
               b->error);
    /* A regression is the line a farm log is searched for: one line on stderr per job whose
     * golden compare failed or found no golden (as a JSON event's error with --progress=json). */
    const char *verdict = json_string_value(json_object_get(b->compare, "status"));
    if (!stream && verdict && strcmp(verdict, "passed"))
        fprintf(stderr, "maskbake batch: %s: %s\n", b->name,
                b->code == JOB_COMPARE_FAILED ? b->error : json_string_value(json_object_get(b->compare, "message")));
}

static void xml_escaped(FILE *f, const char *s)
{
    for (; *s; ++s)
        switch (*s) {
        case '<': fputs("&lt;", f); break;
        case '>': fputs("&gt;", f); break;
        case '&': fputs("&amp;", f); break;
        case '"': fputs("&quot;", f); break;
        default:
            if ((unsigned char)*s >= 0x20 || *s == '\t')
                fputc(*s, f);
        }
}

/* The JUnit file's jobs and total seconds, for write_junit's stream. */
typedef struct junit_file {
    const batch_job *jobs;
    size_t n;
    double seconds;
} junit_file;

static mb_result junit_stream(FILE *f, void *user, mb_error *err)
{
    (void)err;
    const junit_file *j = user;
    const batch_job *jobs = j->jobs;
    const size_t n = j->n;
    const double seconds = j->seconds;
    size_t failures = 0, tests = 0;
    for (size_t i = 0; i < n; ++i)
        if (jobs[i].status) {
            ++tests;
            failures += !strcmp(jobs[i].status, "failed");
        }
    fprintf(f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites tests=\"%zu\" failures=\"%zu\" time=\"%.3f\">\n"
               "  <testsuite name=\"maskbake batch\" tests=\"%zu\" failures=\"%zu\" errors=\"0\" time=\"%.3f\">\n",
            tests, failures, seconds, tests, failures, seconds);
    for (size_t i = 0; i < n; ++i) {
        const batch_job *b = &jobs[i];
        if (!b->status)
            continue;
        fputs("    <testcase classname=\"maskbake.batch\" name=\"", f);
        xml_escaped(f, b->name);
        fprintf(f, "\" time=\"%.3f\"", b->seconds);
        if (!strcmp(b->status, "failed")) {
            fputs(">\n      <failure message=\"", f);
            xml_escaped(f, b->error);
            fputs("\"/>\n    </testcase>\n", f);
        } else {
            fputs("/>\n", f);
        }
    }
    fputs("  </testsuite>\n</testsuites>\n", f);
    return MB_OK;
}

/* Writes the JUnit XML to path (a temporary beside it, renamed); MB_ERR_OUTPUT when it cannot. */
static mb_result write_junit(const char *path, const batch_job *jobs, size_t n, double seconds, mb_error *err)
{
    junit_file j = {jobs, n, seconds};
    return mb_file_write_atomic(path, junit_stream, &j, err);
}

/* batch.json's document, for write_summary's stream. */
typedef struct summary_file {
    const char *path;
    const json_t *root;
} summary_file;

static mb_result summary_stream(FILE *f, void *user, mb_error *err)
{
    const summary_file *s = user;
    if (json_dumpf(s->root, f, JSON_INDENT(2)) != 0)
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: write failed: %s", s->path, strerror(errno ? errno : EIO));
    return MB_OK;
}

/* Writes batch.json to path (a temporary beside it, renamed); MB_ERR_OUTPUT when it cannot. */
static mb_result write_summary(const char *path, const batch_job *jobs, size_t n, double seconds, int stopped,
                               mb_error *err)
{
    json_t *list = json_array();
    for (size_t i = 0; i < n; ++i) {
        const batch_job *b = &jobs[i];
        if (!b->status && !stopped)
            continue; /* another shard's job */
        json_array_append_new(list, json_pack("{s:s, s:s, s:f, s:s, s:O?, s:O*, s:s?}", "name", b->name, "status",
                                              b->status ? b->status : "failed", "seconds", b->seconds, "out",
                                              b->out, "outputs", b->outputs, "compare", b->compare, "error",
                                              b->status && strcmp(b->status, "failed") ? NULL
                                              : b->status ? b->error : "not run: the batch was stopped"));
    }
    json_t *root = json_pack("{s:s, s:f, s:b, s:o}", "maskbake", MB_VERSION_STRING, "seconds", seconds, "stopped",
                             stopped, "jobs", list);
    summary_file s = {path, root};
    mb_result r = mb_file_write_atomic(path, summary_stream, &s, err);
    json_decref(root);
    return r;
}

/* ---------------------------------------------------------------- the batch's own files */

/* Whether path is a file an older maskbake's batch wrote, in a folder without a record of its
 * output sets (maskbake/output.h), so it may be replaced as the batch's own: a summary (a JSON object
 * with a "maskbake" version and a "jobs" list), a tagged page, a JUnit file of "maskbake batch". */
static int older_batch_file(const char *path, int kind)
{
    char record[PATH_MAX];
    struct stat st;
    char *dir = folder_of(path);
    const int recorded = !dir || snprintf(record, sizeof record, "%s/" MB_OUTPUT_RECORD, dir) >= (int)sizeof record ||
                         lstat(record, &st) == 0;
    free(dir);
    if (recorded || lstat(path, &st) != 0 || !S_ISREG(st.st_mode))
        return 0;
    if (kind == 'i')
        return mb_html_is_maskbake_page(path);
    if (kind == 'j') {
        char head[1024] = "";
        FILE *f = fopen(path, "rb");
        const size_t n = f ? fread(head, 1, sizeof head - 1, f) : 0;
        if (f)
            fclose(f);
        head[n] = 0;
        return strstr(head, "<testsuite name=\"maskbake batch\"") != NULL;
    }
    json_t *old = json_load_file(path, 0, NULL);
    const int ours = json_is_string(json_object_get(old, "maskbake")) && json_is_array(json_object_get(old, "jobs"));
    json_decref(old);
    return ours;
}

/* The batch's own files: the summary (kind 's'), index.html beside it ('i'), the JUnit file
 * ('j', when asked for). */
typedef struct own_files {
    const char *path[3];
    int kind[3], count;
    char index[PATH_MAX];
    char *folder; /* the summary's */
} own_files;

/* Lists the files; o->folder is the caller's to free (NULL without memory). */
static void own_files_list(const char *summary, const char *junit, own_files *o)
{
    o->folder = folder_of(summary);
    snprintf(o->index, sizeof o->index, "%s/index.html", o->folder ? o->folder : ".");
    o->count = 0;
    o->path[o->count] = summary, o->kind[o->count++] = 's';
    o->path[o->count] = o->index, o->kind[o->count++] = 'i';
    if (junit)
        o->path[o->count] = junit, o->kind[o->count++] = 'j';
}

/* Before any job runs: each of the batch's own files may be replaced (maskbake/output.h), or
 * exit 4 naming the first that may not, so a file of the user's in the way costs no bake. */
static int check_own_files(const own_files *o, int force)
{
    mb_error err = {{0}};
    for (int i = 0; i < o->count; ++i) {
        mb_result r = mb_output_guard_may_replace(o->path[i], older_batch_file(o->path[i], o->kind[i]), force,
                                                    MB_CLI_FORCE_HINT, &err);
        if (r != MB_OK)
            return mb_cli_fail(CMD, r, &err);
    }
    return 0;
}

/* Writes the batch's own files through the output sets of their folders (maskbake/output.h),
 * committed together at the end: 0, or 4 after saying which could not be written. A file that
 * fails is left out and the others are still committed, so a summary is kept whenever it can be. */
static int write_own_files(const own_files *o, int force, const batch_job *jobs, size_t n, double seconds,
                           int stopped)
{
    mb_output_stage *stage = mb_output_stage_new("batch", NULL, force, MB_CLI_FORCE_HINT);
    const char *staged[3] = {NULL, NULL, NULL};
    int code = 0;
    for (int i = 0; i < o->count; ++i) {
        mb_error err = {{0}};
        mb_result r = stage ? mb_output_stage_add(stage, o->path[i], older_batch_file(o->path[i], o->kind[i]),
                                                  &staged[i], &err)
                            : mb_error_set(&err, MB_ERR_NOMEM, "out of memory");
        if (r == MB_OK) {
            if (o->kind[i] == 's')
                r = write_summary(staged[i], jobs, n, seconds, stopped, &err);
            else if (o->kind[i] == 'i')
                r = staged[0] ? mb_batch_index_write(staged[0], staged[i], o->folder ? o->folder : ".", &err)
                              : mb_error_set(&err, MB_ERR_OUTPUT, "%s: not written without its summary", o->path[i]);
            else
                r = write_junit(staged[i], jobs, n, seconds, &err);
        }
        if (r != MB_OK) {
            /* said of the file, not of its staged copy (a staged write names the latter) */
            const char *why = staged[i] && strstr(err.message, ": ") ? strrchr(err.message, ':') + 2 : err.message;
            fprintf(stderr, "maskbake batch: %s%s%s\n", staged[i] ? o->path[i] : "", staged[i] ? ": not written: " : "",
                    why);
            if (o->kind[i] == 's')
                staged[0] = NULL;
            code = 4;
        }
    }
    mb_error err = {{0}};
    if (stage && mb_output_stage_commit(stage, &err) != MB_OK)
        code = mb_cli_fail(CMD, MB_ERR_OUTPUT, &err);
    mb_output_stage_free(stage);
    return code;
}

int mb_cmd_batch(int argc, char **argv)
{
    const char *manifest = NULL, *junit = NULL, *summary = NULL;
    long parallel = 1, shard_k = 1, shard_n = 1;
    int force = 0, json_progress = 0, golden_missing_ok = 0, golden_diff = 0, golden_options = 0;
    const char *golden = NULL;
    mb_compare_limits limits = {0};
    for (int i = 1; i < argc; ++i) {
        const char *o = argv[i];
        if (!strcmp(o, "--help") || !strcmp(o, "-h")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(o, "-j") || !strcmp(o, "--jobs")) {
            if (i + 1 >= argc || !mb_cli_parse_int(argv[++i], 1, 1024, &parallel))
                return mb_cli_usage_error(CMD, "%s takes a whole number of jobs from 1", o);
        } else if (!strcmp(o, "--junit") || !strcmp(o, "--summary")) {
            if (i + 1 >= argc)
                return mb_cli_usage_error(CMD, "%s takes a file", o);
            *(o[2] == 'j' ? &junit : &summary) = argv[++i];
        } else if (!strcmp(o, "--force")) {
            force = 1;
        } else if (!strcmp(o, "--golden")) {
            struct stat st;
            if (i + 1 >= argc || stat(argv[i + 1], &st) != 0 || !S_ISDIR(st.st_mode))
                return mb_cli_usage_error(CMD, "--golden takes an existing folder of golden output folders%s%s",
                                          i + 1 < argc ? ": " : "", i + 1 < argc ? argv[i + 1] : "");
            golden = argv[++i];
        } else if (!strcmp(o, "--max-rmse") || !strcmp(o, "--max-abs") || !strcmp(o, "--psnr-min") ||
                   !strcmp(o, "--max-bias")) {
            mb_error err = {{0}};
            if (mb_cli_parse_compare_limit(o, i + 1 < argc ? argv[++i] : NULL, &limits, &err))
                return mb_cli_usage_error(CMD, "%s", err.message);
            golden_options = 1;
        } else if (!strcmp(o, "--golden-missing")) {
            if (i + 1 >= argc || (strcmp(argv[i + 1], "ok") && strcmp(argv[i + 1], "fail")))
                return mb_cli_usage_error(CMD, "--golden-missing takes ok or fail");
            golden_missing_ok = !strcmp(argv[++i], "ok");
            golden_options = 1;
        } else if (!strcmp(o, "--golden-diff")) {
            golden_diff = golden_options = 1;
        } else if (!strcmp(o, "--progress=json") || !strcmp(o, "--progress=none")) {
            json_progress = o[11] == 'j';
        } else if (!strcmp(o, "--shard-jobs")) {
            char k[32], n[32], extra;
            if (i + 1 >= argc || sscanf(argv[++i], "%31[0-9]/%31[0-9]%c", k, n, &extra) != 2 ||
                !mb_cli_parse_int(n, 1, 1000000, &shard_n) || !mb_cli_parse_int(k, 1, shard_n, &shard_k))
                return mb_cli_usage_error(CMD, "--shard-jobs takes K/N with 1 <= K <= N");
        } else if (o[0] == '-' || manifest) {
            return mb_cli_usage_error(CMD, "unexpected argument '%s'", o);
        } else {
            manifest = o;
        }
    }
    if (!manifest)
        return mb_cli_usage_error(CMD, "a MANIFEST is required");
    if (golden_options && !golden)
        return mb_cli_usage_error(CMD, "--max-rmse, --max-abs, --psnr-min, --max-bias, --golden-missing and "
                                  "--golden-diff need --golden DIR");

    /* A job's line goes out when it ends, also into a pipe (a farm's log, `| tee`), so a reader
     * that goes away stops the batch then (SIGPIPE, cli/stop.h), not at its exit. */
    setvbuf(stdout, NULL, _IOLBF, 0);
    char *dir = folder_of(manifest);
    batch_job *jobs = NULL;
    size_t n = 0;
    json_t *root = NULL;
    int code = read_manifest(manifest, dir, &jobs, &n, &root);
    if (code) {
        free(dir);
        return code;
    }
    golden_names(jobs, n);
    if ((code = check_outputs(manifest, jobs, n)) != 0) {
        for (size_t i = 0; i < n; ++i)
            free(jobs[i].resolved_out);
        free(jobs);
        json_decref(root);
        free(dir);
        return code;
    }
    char summary_path[PATH_MAX];
    snprintf(summary_path, sizeof summary_path, "%s/batch.json", dir);
    if (!summary)
        summary = summary_path;
    own_files own;
    own_files_list(summary, junit, &own);
    if ((code = check_own_files(&own, force)) != 0) {
        for (size_t i = 0; i < n; ++i)
            free(jobs[i].resolved_out);
        free(jobs);
        json_decref(root);
        free(own.folder);
        free(dir);
        return code;
    }

    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    if (cores < 1)
        cores = 1;
    batch_run run;
    memset(&run, 0, sizeof run);
    pthread_mutex_init(&run.lock, NULL);
    pthread_cond_init(&run.ended, NULL);
    run.threads = cores / parallel > 1 ? (int)(cores / parallel) : 1;
    run.force = force;
    run.golden = golden;
    run.limits = limits;
    run.golden_missing_ok = golden_missing_ok;
    run.golden_diff = golden_diff;
    atomic_init(&run.cancel, 0);
    mb_progress_stream stream = {stderr, PTHREAD_MUTEX_INITIALIZER};
    run.progress = json_progress ? &stream : NULL;
    scene_cache_init(&run.cache, SCENE_CACHE_SLOTS, SCENE_CACHE_BYTES);
    if (mb_identity_build(NULL, &run.build, NULL) != MB_OK)
        run.build = 0; /* each job then says why it cannot be stamped */

    /* The stop handlers (cli/stop.h, installed by main) run on this thread: the job threads
     * (and the threads they start) block the signals a kill sends, so no bake's system call is
     * interrupted. A SIGPIPE goes to the thread whose write found the pipe closed. This thread
     * notices the stop within 0.1 s and cancels the running bakes. */
    sigset_t stop_set, main_set;
    sigemptyset(&stop_set);
    mb_stop_blockable(&stop_set);

    /* A bake job holds its settings and its staged paths on the stack (about 0.5 MB): ask for
     * room whatever RLIMIT_STACK the batch was started with. */
    pthread_attr_t job_attr;
    pthread_attr_init(&job_attr);
    pthread_attr_setstacksize(&job_attr, (size_t)16 << 20);

    const double t0 = mb_seconds_now();
    size_t next = 0;
    long running = 0;
    pthread_mutex_lock(&run.lock);
    for (;;) {
        while (!mb_stop_signal() && running < parallel && next < n) {
            batch_job *b = &jobs[next];
            if ((long)(next++ % (size_t)shard_n) != shard_k - 1)
                continue;
            b->t_start = mb_seconds_now();
            b->run = &run;
            b->state = JOB_RUNNING;
            event(run.progress, b, "start");
            pthread_sigmask(SIG_BLOCK, &stop_set, &main_set);
            const int started = pthread_create(&b->thread, &job_attr, run_job, b);
            pthread_sigmask(SIG_SETMASK, &main_set, NULL);
            if (started != 0) {
                b->state = JOB_REPORTED;
                b->status = "failed";
                snprintf(b->error, sizeof b->error, "cannot start: %s", strerror(started));
                report_job(b, run.progress);
                continue;
            }
            ++running;
        }
        if (!running)
            break;
        if (mb_stop_signal())
            atomic_store(&run.cancel, 1);
        /* Woken by a job's end, or every 0.1 s to notice a signal. */
        struct timespec until;
        clock_gettime(CLOCK_REALTIME, &until);
        until.tv_nsec += 100 * 1000 * 1000;
        if (until.tv_nsec >= 1000 * 1000 * 1000)
            until.tv_sec += 1, until.tv_nsec -= 1000 * 1000 * 1000;
        pthread_cond_timedwait(&run.ended, &run.lock, &until);
        for (size_t i = 0; i < n; ++i) {
            batch_job *b = &jobs[i];
            if (b->state != JOB_ENDED)
                continue;
            pthread_mutex_unlock(&run.lock);
            pthread_join(b->thread, NULL);
            pthread_mutex_lock(&run.lock);
            b->state = JOB_REPORTED;
            --running;
            b->seconds = mb_seconds_now() - b->t_start;
            b->status = b->code == 0 ? "ok" : b->code == JOB_CACHED ? "cached" : "failed";
            if (b->code && b->code != JOB_CACHED && atomic_load(&run.cancel)) {
                snprintf(b->error, sizeof b->error, "stopped by signal %d", mb_stop_signal());
                if (b->out[0])
                    remove_temp_files(b->out, getpid());
            }
            report_job(b, run.progress);
        }
    }
    pthread_mutex_unlock(&run.lock);
    pthread_attr_destroy(&job_attr);
    const int stopped = mb_stop_signal();
    const double seconds = mb_seconds_now() - t0;
    size_t failed = 0, ran = 0;
    for (size_t i = 0; i < n; ++i)
        if (jobs[i].status) {
            ++ran;
            failed += !strcmp(jobs[i].status, "failed");
        }
    code = failed || stopped ? 1 : 0;
    if (write_own_files(&own, force, jobs, n, seconds, stopped != 0))
        code = 4;
    free(own.folder);
    if (stopped)
        fprintf(stderr, "maskbake batch: stopped by signal %d; finished outputs kept\n", stopped);
    printf("maskbake batch: %zu jobs, %zu failed, %.2f s, %d high polys loaded and %d scenes built for %d jobs -> %s\n",
           ran, failed, seconds, run.cache.loads, run.cache.builds, run.cache.uses, summary);
    scene_cache_free(&run.cache);
    pthread_cond_destroy(&run.ended);
    pthread_mutex_destroy(&run.lock);
    for (size_t i = 0; i < n; ++i) {
        json_decref(jobs[i].outputs);
        json_decref(jobs[i].compare);
        free(jobs[i].resolved_out);
    }
    free(jobs);
    json_decref(root);
    free(dir);
    return code;
}
