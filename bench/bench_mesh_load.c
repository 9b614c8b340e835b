/* bench_mesh_load.c - how fast a sculpt-sized binary PLY loads through mb_mesh_load.
 *
 * usage: bench_mesh_load [TRIANGLES] [DIR]   (default 4000000 triangles, $TMPDIR or /tmp)
 *        bench_mesh_load --load FILE            (time loading an existing mesh file)
 *
 * Builds a displaced grid of about TRIANGLES triangles in memory, writes it once as binary PLY
 * with mb_mesh_save, then re-runs itself with --load on that file, so the load is timed and its
 * peak RSS measured in a fresh process that never held the generated mesh. Prints wall and CPU
 * seconds of mb_mesh_load (which includes validation), triangles per second, peak RSS and peak
 * bytes per triangle. */
#define _POSIX_C_SOURCE 200809L
#include "maskbake.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static mb_result make_grid(size_t triangles, mb_mesh *m, mb_error *err)
{
    size_t n = (size_t)ceil(sqrt((double)triangles / 2.0)); /* n x n quads */
    if (n < 1)
        n = 1;
    mb_result r = mb_mesh_alloc(m, (n + 1) * (n + 1), 2 * n * n, 0, 0, 0, err);
    if (r != MB_OK)
        return r;
    for (size_t j = 0; j <= n; ++j)
        for (size_t i = 0; i <= n; ++i) {
            double x = (double)i / n * 2 - 1, z = (double)j / n * 2 - 1;
            double *p = m->positions + 3 * (j * (n + 1) + i);
            p[0] = x;
            p[1] = 0.05 * sin(17 * x) * cos(13 * z) + 0.01 * sin(91 * x + 57 * z);
            p[2] = z;
        }
    uint32_t *t = m->indices;
    for (size_t j = 0; j < n; ++j)
        for (size_t i = 0; i < n; ++i) {
            uint32_t a = (uint32_t)(j * (n + 1) + i), b = a + 1, c = a + (uint32_t)(n + 1), d = c + 1;
            *t++ = a; *t++ = c; *t++ = b;
            *t++ = b; *t++ = c; *t++ = d;
        }
    return MB_OK;
}

static double cpu_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int load_only(const char *path)
{
    mb_error err = {{0}};
    mb_mesh m;
    uint64_t rss_before = mb_peak_rss_bytes();
    double t0 = mb_seconds_now(), c0 = cpu_seconds();
    mb_result r = mb_mesh_load(path, NULL, &m, &err);
    double t1 = mb_seconds_now(), c1 = cpu_seconds();
    uint64_t rss = mb_peak_rss_bytes();
    if (r != MB_OK) {
        fprintf(stderr, "bench_mesh_load: %s\n", err.message);
        return 1;
    }
    size_t n = m.triangle_count;
    size_t mesh_bytes = m.vertex_count * 3 * sizeof(double) + n * 3 * sizeof(uint32_t);
    printf("mesh_load: %zu triangles, %zu vertices\n", n, m.vertex_count);
    printf("mesh_load: mb_mesh_load %.3f s wall, %.3f s CPU, %.2f Mtriangles/s (wall)\n", t1 - t0, c1 - c0,
           n / (t1 - t0) / 1e6);
    printf("mesh_load: peak RSS %.1f MB (%.1f MB at process start), %.1f bytes/triangle; "
           "the loaded mesh holds %.1f bytes/triangle\n",
           rss / 1e6, rss_before / 1e6, (double)rss / n, (double)mesh_bytes / n);
    mb_mesh_free(&m);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc == 3 && !strcmp(argv[1], "--load"))
        return load_only(argv[2]);
    size_t triangles = argc > 1 ? (size_t)strtoull(argv[1], NULL, 10) : 4000000;
    const char *dir = argc > 2 ? argv[2] : (getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp");
    char path[1024];
    snprintf(path, sizeof path, "%s/bench_mesh_load-%ld.ply", dir, (long)getpid());

    mb_error err = {{0}};
    mb_mesh grid;
    double t0 = mb_seconds_now();
    if (make_grid(triangles, &grid, &err) != MB_OK || mb_mesh_save(path, &grid, &err) != MB_OK) {
        fprintf(stderr, "bench_mesh_load: %s\n", err.message);
        return 1;
    }
    size_t made = grid.triangle_count, verts = grid.vertex_count;
    mb_mesh_free(&grid);
    double t1 = mb_seconds_now();
    struct stat st;
    long size = stat(path, &st) == 0 ? (long)st.st_size : 0;
    printf("mesh_load: wrote %zu triangles, %zu vertices as binary PLY, %.1f MB (built+saved in %.2f s)\n", made,
           verts, size / 1e6, t1 - t0);
    fflush(stdout);
    pid_t pid = fork();
    if (pid == 0) {
        execl("/proc/self/exe", argv[0], "--load", path, (char *)NULL);
        _exit(127);
    }
    int status = 1;
    if (pid > 0)
        waitpid(pid, &status, 0);
    remove(path);
    return pid > 0 && WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}
