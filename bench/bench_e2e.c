/* bench_e2e.c - peak memory and seconds of a whole `maskbake bake` on a sculpt-sized OBJ, run as
 * a separate process, as a user runs it.
 *
 * Writes the sculpt fixture (sculpt_files.h) of about TRIANGLES high-poly triangles as an OBJ with
 * v, vt and vn, and its 1200-triangle low poly as low.obj, into DIR/bench_e2e-PID. Then runs
 *   1. the start-up footprint: `maskbake bake` of the low poly onto itself at 64x64, whose peak
 *      RSS is the libraries, threads and buffers every run pays whatever the mesh;
 *   2. for each size: `maskbake bake --low low.obj --high sculpt.obj --size N --samples S
 *      --progress=json`, reading the child's progress lines to learn which stage it is in and
 *      its VmHWM from /proc at each change of stage, so the stage that sets the peak is named;
 *      the peak itself is the child's ru_maxrss (wait4).
 * Prints per size: the stage seconds from report.json, the peak, the peak minus the footprint,
 * and that per high-poly triangle after 16 bytes per texel (target <= 150). Exits 1 if a bake
 * fails. The files are removed unless --keep is given.
 *
 * usage: bench_e2e [--triangles N] [--sizes N,N,...] [--samples N] [--threads N] [--dir DIR]
 *                  [--keep] [--files DIR] [--maskbake PATH]
 * --files DIR bakes DIR/sculpt.obj and DIR/low.obj that an earlier --keep run left (nothing is
 * generated or removed).
 * (defaults: 4200000 triangles, size 2048, 64 samples, all cores, $TMPDIR or /tmp, the maskbake
 * built with this benchmark)
 */
#define _GNU_SOURCE
#include "sculpt_files.h"

#include <errno.h>
#include <fcntl.h>
#include <jansson.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#ifndef MB_MASKBAKE
#define MB_MASKBAKE "maskbake"
#endif

#define MAX_STAGES 16
#define MAX_SIZES 4

typedef struct stage_mark {
    char name[16];
    uint64_t hwm_at_end; /* the child's VmHWM when the next stage began (or at exit) */
    uint64_t rss_at_end; /* and its VmRSS then (0 at exit) */
    double seconds_at_start;
} stage_mark;

typedef struct child_run {
    int status;
    double wall;
    uint64_t maxrss; /* bytes, from wait4 */
    stage_mark stages[MAX_STAGES];
    int stage_count;
} child_run;

/* A field (kB) of /proc/PID/status in bytes, 0 if unknown. */
static uint64_t status_bytes(pid_t pid, const char *key)
{
    char path[64], line[256];
    snprintf(path, sizeof path, "/proc/%d/status", (int)pid);
    FILE *f = fopen(path, "r");
    uint64_t v = 0;
    size_t n = strlen(key);
    while (f && fgets(line, sizeof line, f))
        if (!strncmp(line, key, n) && line[n] == ':') {
            v = (uint64_t)strtoull(line + n + 1, NULL, 10) * 1024u;
            break;
        }
    if (f)
        fclose(f);
    return v;
}

/* The stage named by a progress line ({"stage":"bake",...}), or NULL. */
static int stage_of_line(const char *line, char out[16])
{
    const char *p = strstr(line, "\"stage\":\"");
    if (!p)
        return 0;
    p += 9;
    size_t n = strcspn(p, "\"");
    if (n == 0 || n >= 16)
        return 0;
    memcpy(out, p, n);
    out[n] = 0;
    return 1;
}

/* Runs argv as a child with stderr read through a pipe for progress lines; stdout discarded. */
static int run_child(char *const argv[], child_run *run)
{
    memset(run, 0, sizeof *run);
    int fds[2];
    if (pipe(fds) != 0)
        return 0;
    fflush(stdout);
    double t0 = mb_seconds_now();
    pid_t pid = fork();
    if (pid < 0)
        return 0;
    if (pid == 0) {
        int devnull = open("/dev/null", O_WRONLY);
        if (devnull >= 0)
            dup2(devnull, STDOUT_FILENO);
        dup2(fds[1], STDERR_FILENO);
        close(fds[0]);
        close(fds[1]);
        execv(argv[0], argv);
        _exit(127);
    }
    close(fds[1]);
    char buf[8192], line[1024];
    size_t used = 0;
    for (;;) {
        struct pollfd pfd = {fds[0], POLLIN, 0};
        int ready = poll(&pfd, 1, 200);
        if (ready < 0 && errno == EINTR)
            continue;
        if (ready <= 0)
            continue;
        ssize_t got = read(fds[0], buf, sizeof buf);
        if (got <= 0)
            break;
        for (ssize_t i = 0; i < got; ++i) {
            if (buf[i] != '\n') {
                if (used + 1 < sizeof line)
                    line[used++] = buf[i];
                continue;
            }
            line[used] = 0;
            used = 0;
            char stage[16];
            if (!stage_of_line(line, stage)) {
                fprintf(stderr, "  child: %s\n", line); /* an error or warning line */
                continue;
            }
            stage_mark *last = run->stage_count ? &run->stages[run->stage_count - 1] : NULL;
            if (last && !strcmp(last->name, stage))
                continue;
            if (last) {
                last->hwm_at_end = status_bytes(pid, "VmHWM");
                last->rss_at_end = status_bytes(pid, "VmRSS");
            }
            if (run->stage_count < MAX_STAGES) {
                stage_mark *m = &run->stages[run->stage_count++];
                snprintf(m->name, sizeof m->name, "%s", stage);
                m->seconds_at_start = mb_seconds_now() - t0;
            }
        }
    }
    close(fds[0]);
    struct rusage ru;
    int status = 0;
    while (wait4(pid, &status, 0, &ru) < 0 && errno == EINTR) {
    }
    run->wall = mb_seconds_now() - t0;
    run->maxrss = (uint64_t)ru.ru_maxrss * 1024u;
    if (run->stage_count)
        run->stages[run->stage_count - 1].hwm_at_end = run->maxrss;
    run->status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    return 1;
}

static double report_seconds(const json_t *report, const char *key)
{
    json_t *v = json_object_get(json_object_get(report, "seconds"), key);
    return json_is_number(v) ? json_number_value(v) : -1;
}

int main(int argc, char **argv)
{
    long triangles = 4200000, samples = 64, threads = 0;
    int sizes[MAX_SIZES] = {2048}, size_count = 1, keep = 0;
    const char *dir = getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp", *maskbake = MB_MASKBAKE, *files = NULL;
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--keep")) {
            keep = 1;
        } else if (v && !strcmp(a, "--triangles")) {
            triangles = atol(v), ++i;
        } else if (v && !strcmp(a, "--samples")) {
            samples = atol(v), ++i;
        } else if (v && !strcmp(a, "--threads")) {
            threads = atol(v), ++i;
        } else if (v && !strcmp(a, "--dir")) {
            dir = v, ++i;
        } else if (v && !strcmp(a, "--files")) {
            files = v, keep = 1, ++i;
        } else if (v && !strcmp(a, "--maskbake")) {
            maskbake = v, ++i;
        } else if (v && !strcmp(a, "--sizes")) {
            size_count = 0;
            for (char *p = argv[++i]; *p && size_count < MAX_SIZES;) {
                sizes[size_count++] = (int)strtol(p, &p, 10);
                p += *p == ',';
            }
        } else {
            fprintf(stderr, "usage: bench_e2e [--triangles N] [--sizes N,N,...] [--samples N] [--threads N] "
                            "[--dir DIR] [--keep] [--files DIR] [--maskbake PATH]\n");
            return 2;
        }
    }
    char sub[1024], high_path[1100], low_path[1100], out_path[1100];
    if (files)
        snprintf(sub, sizeof sub, "%s", files);
    else
        snprintf(sub, sizeof sub, "%s/bench_e2e-%ld", dir, (long)getpid());
    if (!files && mkdir(sub, 0777) != 0) {
        perror(sub);
        return 1;
    }
    snprintf(high_path, sizeof high_path, "%s/sculpt.obj", sub);
    snprintf(low_path, sizeof low_path, "%s/low.obj", sub);

    /* ---- the files; their triangle count from maskbake's own loader when reused */
    mb_error err = {{0}};
    mb_mesh low = {0}, high = {0};
    float *vertex_uv = NULL;
    double t0 = mb_seconds_now();
    if (files) {
        if (mb_mesh_load(high_path, NULL, &high, &err) != MB_OK || mb_mesh_load(low_path, NULL, &low, &err) != MB_OK) {
            fprintf(stderr, "bench_e2e: %s\n", err.message);
            return 1;
        }
    } else if (bench_sculpt_with_attributes((size_t)triangles, &low, &high, &vertex_uv, &err) != MB_OK) {
        fprintf(stderr, "bench_e2e: %s\n", err.message);
        return 1;
    }
    if (!files &&
        (!bench_write_sculpt_obj(high_path, sub, &high, vertex_uv) || mb_mesh_save(low_path, &low, &err) != MB_OK)) {
        fprintf(stderr, "bench_e2e: cannot write the meshes into %s: %s\n", sub, err.message);
        return 1;
    }
    const size_t high_triangles = high.triangle_count;
    struct stat st;
    stat(high_path, &st);
    printf("e2e: %s: %zu triangles, %zu vertices, %.0f MB OBJ with vt and vn; low poly %zu triangles "
           "(%s in %.1f s)\n", high_path, high.triangle_count, high.vertex_count, (double)st.st_size / 1e6,
           low.triangle_count, files ? "read" : "written", mb_seconds_now() - t0);
    free(vertex_uv);
    mb_mesh_free(&high);
    mb_mesh_free(&low);
    {
        FILE *la = fopen("/proc/loadavg", "r");
        char text[64] = "?";
        if (la && fgets(text, sizeof text, la))
            text[strcspn(text, "\n")] = 0;
        if (la)
            fclose(la);
        printf("e2e: load average %s, %ld cores\n", text, sysconf(_SC_NPROCESSORS_ONLN));
    }

    /* ---- 1. the start-up footprint */
    char threads_text[32], samples_text[32], size_text[32];
    snprintf(threads_text, sizeof threads_text, "%ld", threads > 0 ? threads : sysconf(_SC_NPROCESSORS_ONLN));
    snprintf(samples_text, sizeof samples_text, "%ld", samples);
    snprintf(out_path, sizeof out_path, "%s/out-footprint", sub);
    char *foot_argv[] = {(char *)maskbake, "bake", "--low", low_path, "--high", low_path, "--out", out_path,
                         "--size", "64", "--samples", "4", "--threads", threads_text, "--progress=json", NULL};
    child_run foot;
    if (!run_child(foot_argv, &foot) || foot.status != 0) {
        fprintf(stderr, "bench_e2e: the footprint bake (%s) failed with exit %d\n", maskbake, foot.status);
        return 1;
    }
    printf("e2e: start-up footprint (a 64x64 bake of the low poly onto itself): peak RSS %.1f MB\n",
           (double)foot.maxrss / 1048576.0);

    /* ---- 2. the bakes */
    int status = 0;
    for (int s = 0; s < size_count; ++s) {
        snprintf(size_text, sizeof size_text, "%d", sizes[s]);
        snprintf(out_path, sizeof out_path, "%s/out-%d", sub, sizes[s]);
        char *bake_argv[] = {(char *)maskbake, "bake", "--low", low_path, "--high", high_path, "--out", out_path,
                             "--size", size_text, "--samples", samples_text, "--threads", threads_text,
                             "--progress=json", NULL};
        child_run run;
        if (!run_child(bake_argv, &run) || run.status != 0) {
            fprintf(stderr, "bench_e2e: the bake at %d^2 failed with exit %d\n", sizes[s], run.status);
            status = 1;
            continue;
        }
        char report_path[1200];
        snprintf(report_path, sizeof report_path, "%s/report.json", out_path);
        json_error_t jerr;
        json_t *report = json_load_file(report_path, 0, &jerr);
        const double texels = (double)sizes[s] * (double)sizes[s];
        const double data = (double)run.maxrss - (double)foot.maxrss;
        const double per_triangle = (data - 16.0 * texels) / (double)high_triangles;
        printf("\ne2e: maskbake bake --size %d --samples %ld --threads %s: %.1f s wall "
               "(load %.2f, scene build %.2f, bake %.2f, padding %.2f, write %.2f)\n",
               sizes[s], samples, threads_text, run.wall, report_seconds(report, "load"),
               report_seconds(report, "scene_build"), report_seconds(report, "bake"),
               report_seconds(report, "padding"), report_seconds(report, "write"));
        printf("e2e: peak RSS %.1f MB; minus the footprint %.1f MB; minus 16 B x %.0f texels: %.1f B per "
               "high-poly triangle (target <= 150): %s; or minus 150 B x %zu triangles: %.1f B per texel\n",
               (double)run.maxrss / 1048576.0, data / 1048576.0, texels, per_triangle,
               per_triangle <= 150 ? "within" : "OVER", high_triangles,
               (data - 150.0 * (double)high_triangles) / texels);
        printf("e2e: at the end of each stage, VmHWM (VmRSS):");
        for (int k = 0; k < run.stage_count; ++k)
            printf(" %s %.1f (%.1f) MB%s", run.stages[k].name, (double)run.stages[k].hwm_at_end / 1048576.0,
                   (double)run.stages[k].rss_at_end / 1048576.0, k + 1 < run.stage_count ? "," : "\n");
        json_decref(report);
    }
    if (!keep) {
        char cmd[1200];
        snprintf(cmd, sizeof cmd, "rm -rf '%s'", sub);
        if (system(cmd) != 0)
            fprintf(stderr, "bench_e2e: could not remove %s\n", sub);
    } else {
        printf("e2e: files kept in %s\n", sub);
    }
    return status;
}
