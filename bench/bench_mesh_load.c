/* bench_mesh_load.c - how fast a sculpt-sized mesh loads through mb_mesh_load, per format,
 * against the rate at which the same file's bytes can merely be read.
 *
 * usage: bench_mesh_load [--keep] [TRIANGLES] [DIR] [FORMATS]
 *            TRIANGLES default 4000000; DIR default $TMPDIR or /tmp;
 *            FORMATS a comma list of obj, ply, glb (default all three);
 *            --keep leaves the files in DIR/bench_mesh_load-PID for runs with --load
 *        bench_mesh_load --load FILE   (time loading an existing mesh file)
 *
 * Builds the sculpt fixture's displaced subdivided cube-sphere of about TRIANGLES triangles,
 * gives it smooth normals and a spherical UV map, and writes it as an OBJ with v, vt and vn
 * (laid out as Blender writes a smooth-shaded sculpt: "%.6f" positions and UVs, "%.4f" normals,
 * f v/t/n corners), as a binary PLY (mb_mesh_save: double xyz, uchar+int face lists) and as a
 * GLB (mb_mesh_save). Each file is then loaded by this program re-run with --load, so the load
 * is timed and its peak RSS measured in a fresh process that never held the generated mesh.
 * That process first reads the whole file with read() into a 4 MiB buffer (the raw read rate,
 * the page cache warm from the write), then runs mb_mesh_load (validation included) and prints
 * MB/s, triangles/s, the ratio to the raw read time and the peak RSS per triangle. The files are
 * removed at the end unless --keep is given. */
#define _POSIX_C_SOURCE 200809L
#include "maskbake.h"
#include "sculpt_files.h"

#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static double cpu_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Seconds to read every byte of path with read(); 0 on failure. */
static double raw_read_seconds(const char *path, size_t *bytes)
{
    enum { BLOCK = 4 << 20 };
    char *buf = malloc(BLOCK);
    int fd = open(path, O_RDONLY);
    *bytes = 0;
    if (!buf || fd < 0) {
        free(buf);
        if (fd >= 0)
            close(fd);
        return 0;
    }
    double t0 = mb_seconds_now();
    ssize_t n;
    unsigned sum = 0;
    while ((n = read(fd, buf, BLOCK)) > 0) {
        *bytes += (size_t)n;
        sum += (unsigned char)buf[n - 1]; /* touch the data so the read cannot be elided */
    }
    double t = mb_seconds_now() - t0;
    close(fd);
    free(buf);
    return sum == 0xffffffffu ? t + 1e-9 : t;
}

/* This process's peak resident set (VmHWM) in bytes. Unlike getrusage's ru_maxrss it starts
 * afresh at exec, so the generating parent's peak does not leak into the loader's figure. */
static uint64_t peak_rss_of_this_image(void)
{
    FILE *f = fopen("/proc/self/status", "r");
    char line[256];
    unsigned long long kb = 0;
    while (f && fgets(line, sizeof line, f))
        if (sscanf(line, "VmHWM: %llu kB", &kb) == 1)
            break;
    if (f)
        fclose(f);
    return (uint64_t)kb * 1024u;
}

static int load_only(const char *path)
{
    const char *dot = strrchr(path, '.');
    const char *fmt = dot ? dot + 1 : "?";
    size_t bytes;
    double raw = raw_read_seconds(path, &bytes);
    mb_error err = {{0}};
    mb_mesh m;
    uint64_t rss_before = peak_rss_of_this_image();
    double t0 = mb_seconds_now(), c0 = cpu_seconds();
    mb_result r = mb_mesh_load(path, NULL, &m, &err);
    double t1 = mb_seconds_now(), c1 = cpu_seconds();
    uint64_t rss = peak_rss_of_this_image();
    if (r != MB_OK) {
        fprintf(stderr, "bench_mesh_load: %s\n", err.message);
        return 1;
    }
    size_t n = m.triangle_count;
    double mb = bytes / 1e6, secs = t1 - t0;
    size_t mesh_bytes = m.vertex_count * 3 * sizeof(double) + n * 3 * sizeof(uint32_t) +
                        (m.normals ? m.vertex_count * 3 * sizeof(float) : 0) +
                        (m.colors ? m.vertex_count * 4 * sizeof(float) : 0) + (m.uvs ? n * 6 * sizeof(float) : 0);
    printf("%s: %zu triangles, %zu vertices, %.1f MB; raw read %.3f s (%.0f MB/s)\n", fmt, n, m.vertex_count, mb,
           raw, raw > 0 ? mb / raw : 0.0);
    printf("%s: mb_mesh_load %.3f s wall, %.3f s CPU: %.1f MB/s, %.2f Mtriangles/s, %.1fx the raw read time\n", fmt,
           secs, c1 - c0, mb / secs, n / secs / 1e6, raw > 0 ? secs / raw : 0.0);
    printf("%s: peak RSS %.1f MB (%.1f MB before the load): %.1f bytes/triangle above that; "
           "the loaded mesh holds %.1f bytes/triangle\n",
           fmt, rss / 1e6, rss_before / 1e6, (double)(rss - rss_before) / n, (double)mesh_bytes / n);
    mb_mesh_free(&m);
    return 0;
}

static int run_child(const char *self, const char *path)
{
    fflush(stdout);
    pid_t pid = fork();
    if (pid == 0) {
        execl("/proc/self/exe", self, "--load", path, (char *)NULL);
        _exit(127);
    }
    int status = 1;
    if (pid > 0)
        waitpid(pid, &status, 0);
    return pid > 0 && WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

int main(int argc, char **argv)
{
    if (argc == 3 && !strcmp(argv[1], "--load"))
        return load_only(argv[2]);
    int keep = argc > 1 && !strcmp(argv[1], "--keep");
    if (keep) {
        --argc;
        ++argv;
    }
    size_t triangles = argc > 1 ? (size_t)strtoull(argv[1], NULL, 10) : 4000000;
    const char *dir = argc > 2 ? argv[2] : (getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp");
    const char *formats = argc > 3 ? argv[3] : "obj,ply,glb";
    char sub[1024];
    snprintf(sub, sizeof sub, "%s/bench_mesh_load-%ld", dir, (long)getpid());
    if (mkdir(sub, 0777) != 0) {
        perror(sub);
        return 1;
    }

    mb_error err = {{0}};
    mb_mesh high;
    float *vertex_uv = NULL;
    double t0 = mb_seconds_now();
    if (bench_sculpt_with_attributes(triangles, NULL, &high, &vertex_uv, &err) != MB_OK) {
        fprintf(stderr, "bench_mesh_load: %s\n", err.message);
        return 1;
    }
    printf("mesh_load: sculpt fixture of %zu triangles, %zu vertices (built in %.2f s)\n", high.triangle_count,
           high.vertex_count, mb_seconds_now() - t0);

    static const char *const all[] = {"obj", "ply", "glb"};
    char paths[3][1100];
    int wanted[3] = {0, 0, 0}, status = 0;
    for (int i = 0; i < 3; ++i) {
        wanted[i] = strstr(formats, all[i]) != NULL;
        snprintf(paths[i], sizeof paths[i], "%s/sculpt.%s", sub, all[i]);
        if (!wanted[i])
            continue;
        t0 = mb_seconds_now();
        int ok;
        if (i == 0) {
            ok = bench_write_sculpt_obj(paths[i], sub, &high, vertex_uv);
        } else if (i == 1) {
            /* a scanned sculpt's PLY: positions and faces only */
            mb_mesh bare = high;
            bare.normals = NULL;
            bare.uvs = NULL;
            ok = mb_mesh_save(paths[i], &bare, &err) == MB_OK;
        } else {
            ok = mb_mesh_save(paths[i], &high, &err) == MB_OK;
        }
        if (!ok) {
            fprintf(stderr, "bench_mesh_load: cannot write %s: %s\n", paths[i], err.message);
            status = 1;
            wanted[i] = 0;
            continue;
        }
        printf("mesh_load: wrote %s in %.2f s\n", paths[i], mb_seconds_now() - t0);
    }
    free(vertex_uv);
    mb_mesh_free(&high);
    for (int i = 0; i < 3; ++i)
        if (wanted[i] && run_child(argv[0], paths[i]) != 0)
            status = 1;
    if (keep) {
        printf("mesh_load: files kept in %s\n", sub);
        return status;
    }
    for (int i = 0; i < 3; ++i)
        remove(paths[i]);
    char mtl[1100];
    snprintf(mtl, sizeof mtl, "%s/sculpt.mtl", sub);
    remove(mtl);
    rmdir(sub);
    return status;
}
