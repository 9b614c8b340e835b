/* cmd_batch.c - `maskbake batch MANIFEST [-j N]`: runs the bake jobs a manifest lists
 * ({"jobs": [path or inline job object, ...]}), N at a time, each in a forked child of this
 * process with cores / N threads, its stderr captured to OUT/bake.log. A job whose stamp
 * (cli/stamp.h) matches is skipped as cached. Writes batch.json and, with --junit, JUnit XML.
 * Exit 0 all passed, 1 any failed (or stopped by a signal), 2 usage, 3 a bad manifest. */
#define _XOPEN_SOURCE 700
#include "cli/bake_args.h"
#include "cli/bake_job.h"
#include "cli/cli.h"
#include "cli/stamp.h"

#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#define CMD "batch"

/* Exit code of a child that found its stamp matching (not an exit code bake uses). */
#define CHILD_CACHED 10
/* Exit code of a probing child (one that only checks the stamp) whose job must be baked. */
#define CHILD_MUST_BAKE 11

typedef struct batch_job {
    char name[128];
    char path[PATH_MAX];   /* the job file, or for an inline job the temp file the child reads */
    int is_inline;
    json_t *inline_job;    /* borrowed from the manifest */
    char out[PATH_MAX];    /* output folder, as the child reported it */
    const char *status;    /* "ok", "failed", "cached", or NULL when never run */
    double seconds;
    json_t *outputs;
    char error[1024];
    pid_t pid;
    int pipe_fd;
    double t_start;
} batch_job;

static char *folder_of(const char *path)
{
    const char *slash = strrchr(path, '/');
    return slash ? strndup(path, (size_t)(slash == path ? 1 : slash - path)) : strdup(".");
}

/* High polys shared between jobs: loaded in the batch process before a job's child is forked,
 * so every child reads the same copy-on-write pages instead of parsing the file again. Keyed
 * by the file's identity (device, inode, size, mtime); at most HIGH_CACHE_SLOTS meshes and
 * HIGH_CACHE_BYTES of files, the oldest loaded evicted first. */
#define HIGH_CACHE_SLOTS 4
#define HIGH_CACHE_BYTES ((off_t)2 << 30)

typedef struct high_entry {
    struct stat st;
    mb_mesh mesh;
    int used;
} high_entry;

typedef struct high_cache {
    high_entry slot[HIGH_CACHE_SLOTS];
    int next; /* the slot to fill next (round robin: the oldest) */
    int loads, hits;
} high_cache;

static int same_file(const struct stat *a, const struct stat *b)
{
    return a->st_dev == b->st_dev && a->st_ino == b->st_ino && a->st_size == b->st_size &&
           a->st_mtim.tv_sec == b->st_mtim.tv_sec && a->st_mtim.tv_nsec == b->st_mtim.tv_nsec;
}

/* The job's high poly path (its "high" key, resolved as the job resolves it), or 0. */
static int job_high_path(const batch_job *b, const char *manifest_dir, char *out, size_t size)
{
    json_t *job = b->is_inline ? json_incref(b->inline_job) : json_load_file(b->path, 0, NULL);
    const char *high = json_string_value(json_object_get(job, "high"));
    int ok = 0;
    if (high) {
        char *dir = b->is_inline ? strdup(manifest_dir) : folder_of(b->path);
        ok = snprintf(out, size, "%s%s%s", high[0] == '/' ? "" : dir, high[0] == '/' ? "" : "/", high) < (int)size;
        free(dir);
    }
    json_decref(job);
    return ok;
}

/* The cached mesh of the job's high poly, loading it on first use; NULL when the job names
 * none, it does not load (the child then reports why), or it is over the byte budget. */
static const high_entry *high_for_job(high_cache *c, const batch_job *b, const char *manifest_dir)
{
    char path[PATH_MAX];
    struct stat st;
    if (!job_high_path(b, manifest_dir, path, sizeof path) || stat(path, &st) != 0 || st.st_size > HIGH_CACHE_BYTES)
        return NULL;
    for (int i = 0; i < HIGH_CACHE_SLOTS; ++i)
        if (c->slot[i].used && same_file(&c->slot[i].st, &st)) {
            ++c->hits;
            return &c->slot[i];
        }
    off_t total = st.st_size;
    for (int i = 0; i < HIGH_CACHE_SLOTS; ++i)
        total += c->slot[i].used ? c->slot[i].st.st_size : 0;
    while (total > HIGH_CACHE_BYTES || c->slot[c->next].used) {
        high_entry *e = &c->slot[c->next];
        if (e->used) {
            total -= e->st.st_size;
            mb_mesh_free(&e->mesh);
            e->used = 0;
        }
        if (total <= HIGH_CACHE_BYTES)
            break;
        c->next = (c->next + 1) % HIGH_CACHE_SLOTS;
    }
    high_entry *e = &c->slot[c->next];
    c->next = (c->next + 1) % HIGH_CACHE_SLOTS;
    /* One reader thread: the batch process stays without a thread pool, so forked children
     * start their own threads cleanly. */
    mb_load_options lo = {.threads = 1};
    mb_error err = {{0}};
    memset(&e->mesh, 0, sizeof e->mesh);
    if (mb_mesh_load(path, &lo, &e->mesh, &err) != MB_OK) {
        mb_mesh_free(&e->mesh);
        return NULL;
    }
    e->st = st;
    e->used = 1;
    ++c->loads;
    return e;
}

static volatile sig_atomic_t stop_signal;

static void on_stop(int sig)
{
    stop_signal = sig;
}

static void usage(FILE *f)
{
    fputs("usage: maskbake batch MANIFEST [-j N] [--junit FILE] [--summary FILE] [--force]\n"
          "                      [--shard-jobs K/N] [--progress=json|none]\n"
          "  MANIFEST         {\"jobs\": [...]}: each a job file path (relative to the manifest's folder)\n"
          "                   or an inline job object (relative paths against the manifest's folder)\n"
          "  -j N             jobs run at a time (1); each gets cores / N threads\n"
          "  --junit FILE     also write JUnit XML, one testcase per job\n"
          "  --summary FILE   where batch.json goes (default: next to the manifest)\n"
          "  --force          rebake jobs whose stamp matches (else they are reported cached)\n"
          "  --shard-jobs K/N run only the jobs i (0-based) with i mod N == K - 1\n"
          "  --progress=json  one JSON line on stderr per job event (start, done, failed, cached)\n"
          "exit codes: 0 all jobs passed, 1 a job failed, 2 usage error, 3 bad manifest\n",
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
        b->pipe_fd = -1;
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

/* The last non-empty line of the file, without the "maskbake bake: " prefix. */
static void last_line(FILE *f, char *out, size_t size)
{
    char line[2048];
    out[0] = 0;
    rewind(f);
    while (fgets(line, sizeof line, f)) {
        line[strcspn(line, "\n")] = 0;
        if (!line[0])
            continue;
        const char *text = strncmp(line, "maskbake bake: ", 15) ? line : line + 15;
        size_t n = strlen(text) < size ? strlen(text) : size - 1;
        memcpy(out, text, n);
        out[n] = 0;
    }
}

/* The canonical text of a job's settings for its stamp: the job object with sorted keys plus
 * the flags the batch adds that change results (--force and --threads do not). */
static char *settings_text(const batch_job *b)
{
    json_t *job = b->is_inline ? json_incref(b->inline_job) : json_load_file(b->path, 0, NULL);
    char *text = job ? json_dumps(job, JSON_COMPACT | JSON_SORT_KEYS) : strdup("");
    json_decref(job);
    return text;
}

/* The forked child: parses the job, checks its stamp, bakes with stderr in OUT/bake.log, and
 * sends "OUT\n" then a JSON result line through fd. A probe stops before baking and exits
 * CHILD_MUST_BAKE (so the batch loads a shared high poly only for jobs that bake). Never
 * returns. */
static void run_child(batch_job *b, int fd, int threads, int force, int probe, const high_entry *shared_high)
{
    signal(SIGTERM, SIG_DFL);
    signal(SIGINT, SIG_DFL);
    double t0 = mb_seconds_now();
    FILE *early = tmpfile();
    if (early)
        dup2(fileno(early), 2);
    if (b->is_inline) {
        FILE *f = fopen(b->path, "wx");
        if (!f || json_dumpf(b->inline_job, f, JSON_INDENT(2)) != 0) {
            fprintf(stderr, "maskbake bake: %s: cannot write the inline job: %s\n", b->path, strerror(errno));
            if (f)
                fclose(f);
        } else {
            fclose(f);
        }
    }
    char threads_text[32];
    snprintf(threads_text, sizeof threads_text, "%d", threads);
    char *argv[] = {"bake", "--job", b->path, "--threads", threads_text, "--quiet", "--progress=none",
                    force ? "--force" : NULL, NULL};
    bake_args a;
    int code = bake_args_parse(force ? 8 : 7, argv, BAKE_CMD_BAKE, &a);
    if (b->is_inline)
        remove(b->path);
    json_t *result = json_object();
    FILE *pipe_out = fdopen(fd, "w");
    mb_error err = {{0}};
    if (code) {
        code = code == -1 ? 2 : code;
        char e[1024];
        if (early)
            last_line(early, e, sizeof e);
        fprintf(pipe_out, "\n");
        json_object_set_new(result, "error", json_string(e));
    } else {
        fprintf(pipe_out, "%s\n", a.out.path);
        fflush(pipe_out);
        char *settings = settings_text(b);
        mb_result r = MB_OK;
        json_t *stamp = mb_stamp_compute(&a, settings, &r, &err);
        free(settings);
        char log[PATH_MAX];
        if (!stamp) {
            code = mb_result_exit_code(r);
            json_object_set_new(result, "error", json_string(err.message));
        } else if (!force && mb_stamp_matches(a.out.path, stamp)) {
            code = CHILD_CACHED;
        } else if (probe) {
            fclose(pipe_out);
            _exit(CHILD_MUST_BAKE);
        } else if ((r = prepare_out_dir(a.out.path, &err)) != MB_OK ||
                   snprintf(log, sizeof log, "%s/bake.log", a.out.path) >= (int)sizeof log) {
            code = mb_result_exit_code(r != MB_OK ? r : MB_ERR_OUTPUT);
            json_object_set_new(result, "error", json_string(err.message));
        } else {
            mb_stamp_remove(a.out.path);
            FILE *lf = fopen(log, "w+");
            if (lf)
                dup2(fileno(lf), 2);
            struct stat st;
            const mb_mesh *high = shared_high && a.high.path && stat(a.high.path, &st) == 0 &&
                                          same_file(&st, &shared_high->st) ? &shared_high->mesh : NULL;
            code = mb_bake_job_run(&a, t0, high, NULL);
            fflush(stderr);
            if (code == 0 && mb_stamp_write(a.out.path, stamp, &err) != MB_OK) {
                fprintf(stderr, "maskbake bake: %s\n", err.message);
                code = 4;
            }
            if (code && lf) {
                char e[1024];
                last_line(lf, e, sizeof e);
                json_object_set_new(result, "error", json_string(e));
            }
        }
        json_decref(stamp);
        if (code == 0 || code == CHILD_CACHED) {
            char report[PATH_MAX];
            snprintf(report, sizeof report, "%s/report.json", a.out.path);
            json_t *r = json_load_file(report, 0, NULL);
            json_object_set(result, "outputs", json_object_get(r, "outputs"));
            json_decref(r);
        }
        bake_args_free(&a);
    }
    json_dumpf(result, pipe_out, JSON_COMPACT);
    fputc('\n', pipe_out);
    fclose(pipe_out);
    _exit(code);
}

static void event(int json, const batch_job *b, const char *what)
{
    if (!json)
        return;
    json_t *o = json_pack("{s:s, s:s}", "event", what, "job", b->name);
    if (strcmp(what, "start"))
        json_object_set_new(o, "seconds", json_real(b->seconds));
    if (!strcmp(what, "failed"))
        json_object_set_new(o, "error", json_string(b->error));
    char *line = json_dumps(o, JSON_COMPACT);
    fprintf(stderr, "%s\n", line);
    free(line);
    json_decref(o);
}

/* Removes what a stopped child left in its folder: temp files (NAME.tmp-PID, core/files.c) and
 * its staging folder (.maskbake-PID-XXXXXX, cli/cmd_bake.c) with the files inside it. */
static void remove_temp_files(const char *dir, pid_t pid)
{
    DIR *d = opendir(dir);
    if (!d)
        return;
    char tail[32], stage[48], path[PATH_MAX];
    snprintf(tail, sizeof tail, ".tmp-%ld", (long)pid);
    snprintf(stage, sizeof stage, ".maskbake-%ld-", (long)pid);
    struct dirent *e;
    while ((e = readdir(d))) {
        size_t n = strlen(e->d_name), t = strlen(tail);
        if (snprintf(path, sizeof path, "%s/%s", dir, e->d_name) >= (int)sizeof path)
            continue;
        if (n > t && !strcmp(e->d_name + n - t, tail))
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

/* Reads the child's result after it ended with wait status ws. */
static void finish_job(batch_job *b, int ws)
{
    b->seconds = mb_seconds_now() - b->t_start;
    FILE *f = fdopen(b->pipe_fd, "r");
    char line[PATH_MAX];
    if (f && fgets(line, sizeof line, f)) {
        line[strcspn(line, "\n")] = 0;
        memcpy(b->out, line, sizeof line);
    }
    json_t *result = f ? json_loadf(f, JSON_DISABLE_EOF_CHECK, NULL) : NULL;
    if (f)
        fclose(f);
    b->pipe_fd = -1;
    const int code = WIFEXITED(ws) ? WEXITSTATUS(ws) : -1;
    b->status = code == 0 ? "ok" : code == CHILD_CACHED ? "cached" : "failed";
    const char *e = json_string_value(json_object_get(result, "error"));
    if (code == -1)
        snprintf(b->error, sizeof b->error, "stopped by signal %d", WTERMSIG(ws));
    else if (code && code != CHILD_CACHED)
        snprintf(b->error, sizeof b->error, "%s", e && e[0] ? e : "failed");
    b->outputs = json_incref(json_object_get(result, "outputs"));
    json_decref(result);
    if (code == -1 && b->out[0])
        remove_temp_files(b->out, b->pid);
    if (b->is_inline)
        remove(b->path);
}

/* Starts the child of job b (a probe, or the bake with the shared high poly): b->pid and
 * b->pipe_fd, or -1 with the job failed. */
static pid_t spawn(batch_job *b, int threads, int force, int probe, const high_entry *shared_high)
{
    int fds[2];
    if (pipe(fds) != 0) {
        b->status = "failed";
        snprintf(b->error, sizeof b->error, "cannot start: %s", strerror(errno));
        return -1;
    }
    fflush(NULL);
    pid_t pid = fork();
    if (pid == 0) {
        close(fds[0]);
        run_child(b, fds[1], threads, force, probe, shared_high);
    }
    close(fds[1]);
    if (pid < 0) {
        close(fds[0]);
        b->status = "failed";
        snprintf(b->error, sizeof b->error, "cannot start: %s", strerror(errno));
        return -1;
    }
    b->pid = pid;
    b->pipe_fd = fds[0];
    return pid;
}

/* The job's end: a JSON event with --progress=json, else a line on stdout. */
static void report_job(const batch_job *b, int json_progress)
{
    event(json_progress, b, strcmp(b->status, "ok") ? b->status : "done");
    if (!json_progress)
        printf("maskbake batch: %-24s %-6s %7.2f s%s%s\n", b->name, b->status, b->seconds, b->error[0] ? "  " : "",
               b->error);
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

static int write_junit(const char *path, const batch_job *jobs, size_t n, double seconds)
{
    char tmp[PATH_MAX];
    mb_error err = {{0}};
    FILE *f = mb_temp_path(path, tmp, sizeof tmp) ? fopen(tmp, "w") : NULL;
    if (!f)
        return 0;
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
    int ok = fclose(f) == 0;
    return ok && mb_commit_file(tmp, path, &err) == MB_OK;
}

static int write_summary(const char *path, const batch_job *jobs, size_t n, double seconds, int stopped)
{
    json_t *list = json_array();
    for (size_t i = 0; i < n; ++i) {
        const batch_job *b = &jobs[i];
        if (!b->status && !stopped)
            continue; /* another shard's job */
        json_array_append_new(list, json_pack("{s:s, s:s, s:f, s:s, s:O?, s:s?}", "name", b->name, "status",
                                              b->status ? b->status : "failed", "seconds", b->seconds, "out",
                                              b->out, "outputs", b->outputs, "error",
                                              b->status && strcmp(b->status, "failed") ? NULL
                                              : b->status ? b->error : "not run: the batch was stopped"));
    }
    json_t *root = json_pack("{s:s, s:f, s:b, s:o}", "maskbake", MB_VERSION_STRING, "seconds", seconds, "stopped",
                             stopped, "jobs", list);
    char tmp[PATH_MAX];
    mb_error err = {{0}};
    int ok = mb_temp_path(path, tmp, sizeof tmp) && json_dump_file(root, tmp, JSON_INDENT(2)) == 0 &&
             mb_commit_file(tmp, path, &err) == MB_OK;
    json_decref(root);
    return ok;
}

int mb_cmd_batch(int argc, char **argv)
{
    const char *manifest = NULL, *junit = NULL, *summary = NULL;
    long parallel = 1, shard_k = 1, shard_n = 1;
    int force = 0, json_progress = 0;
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

    char *dir = folder_of(manifest);
    batch_job *jobs = NULL;
    size_t n = 0;
    json_t *root = NULL;
    int code = read_manifest(manifest, dir, &jobs, &n, &root);
    if (code) {
        free(dir);
        return code;
    }
    char summary_path[PATH_MAX];
    snprintf(summary_path, sizeof summary_path, "%s/batch.json", dir);
    if (!summary)
        summary = summary_path;

    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    if (cores < 1)
        cores = 1;
    const int threads = cores / parallel > 1 ? (int)(cores / parallel) : 1;

    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_stop;
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGINT, &sa, NULL);

    high_cache cache;
    memset(&cache, 0, sizeof cache);
    const double t0 = mb_seconds_now();
    size_t next = 0;
    long running = 0;
    for (;;) {
        while (!stop_signal && running < parallel && next < n) {
            batch_job *b = &jobs[next];
            if ((long)(next++ % (size_t)shard_n) != shard_k - 1)
                continue;
            b->t_start = mb_seconds_now();
            event(json_progress, b, "start");
            const high_entry *shared_high = NULL;
            char high_path[PATH_MAX];
            if (job_high_path(b, dir, high_path, sizeof high_path)) {
                if (spawn(b, threads, force, 1, NULL) < 0)
                    continue;
                int ws;
                while (waitpid(b->pid, &ws, 0) < 0 && errno == EINTR)
                    ;
                if (!WIFEXITED(ws) || WEXITSTATUS(ws) != CHILD_MUST_BAKE) {
                    finish_job(b, ws);
                    report_job(b, json_progress);
                    continue;
                }
                close(b->pipe_fd);
                b->pipe_fd = -1;
                if (stop_signal)
                    break;
                shared_high = high_for_job(&cache, b, dir);
            }
            if (spawn(b, threads, force, 0, shared_high) < 0)
                continue;
            ++running;
        }
        if (!running)
            break;
        int ws;
        pid_t pid = waitpid(-1, &ws, 0);
        if (pid < 0) {
            if (errno == EINTR && stop_signal)
                for (size_t i = 0; i < n; ++i)
                    if (jobs[i].pipe_fd >= 0)
                        kill(jobs[i].pid, SIGTERM);
            continue;
        }
        for (size_t i = 0; i < n; ++i)
            if (jobs[i].pipe_fd >= 0 && jobs[i].pid == pid) {
                finish_job(&jobs[i], ws);
                --running;
                report_job(&jobs[i], json_progress);
            }
    }
    const double seconds = mb_seconds_now() - t0;
    size_t failed = 0, ran = 0;
    for (size_t i = 0; i < n; ++i)
        if (jobs[i].status) {
            ++ran;
            failed += !strcmp(jobs[i].status, "failed");
        }
    code = failed || stop_signal ? 1 : 0;
    if (!write_summary(summary, jobs, n, seconds, stop_signal != 0)) {
        fprintf(stderr, "maskbake batch: %s: cannot write the summary\n", summary);
        code = 4;
    }
    code = mb_batch_index_write(summary) ? 4 : code;
    if (junit && !write_junit(junit, jobs, n, seconds)) {
        fprintf(stderr, "maskbake batch: %s: cannot write the JUnit report\n", junit);
        code = 4;
    }
    if (stop_signal)
        fprintf(stderr, "maskbake batch: stopped by signal %d; finished outputs kept\n", (int)stop_signal);
    printf("maskbake batch: %zu jobs, %zu failed, %.2f s, %d high polys loaded for %d jobs -> %s\n", ran, failed,
           seconds, cache.loads, cache.loads + cache.hits, summary);
    for (int i = 0; i < HIGH_CACHE_SLOTS; ++i)
        if (cache.slot[i].used)
            mb_mesh_free(&cache.slot[i].mesh);
    for (size_t i = 0; i < n; ++i)
        json_decref(jobs[i].outputs);
    free(jobs);
    json_decref(root);
    free(dir);
    return code;
}
