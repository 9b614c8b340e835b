/* bench_gltf.c - throughput of the glTF path: export of a plane with UVs, and loading of a
 * sculpt-sized GLB against the rate at which the same file's bytes can be read.
 *
 * usage: bench_gltf [TRIANGLES] [DIR] [GLB_TRIANGLES]
 *        (defaults 1000000, $TMPDIR or /tmp, 4020000: the sculpt fixture's 4,022,892 triangles)
 *        bench_gltf --load FILE   (time loading an existing .glb/.gltf)
 *
 * Export part, in one process: welded normals + MikkTSpace-compatible tangents, mb_gltf_export
 * to .glb and to .gltf + .bin (vertex splitting, tinygltf serialisation, atomic rename), and
 * mb_gltf_load_mesh of that .glb. Load part: the sculpt fixture of about GLB_TRIANGLES
 * triangles with smooth vertex normals (what a sculpting tool exports: POSITION, NORMAL, u32
 * indices) is saved with mb_mesh_save as .glb and freed; then, on the same file, mb_mesh_load
 * (loader + validation), a plain read() of the file's bytes, and mb_gltf_load_mesh alone are
 * timed, printing MB/s, triangles/s, the ratio to the raw read, and the load's peak RSS above
 * what the process held before it, per triangle. Times are wall seconds, best of REPEAT. */
#define _GNU_SOURCE /* malloc_trim */
#include "maskbake.h"
#include "fixtures.h"
#include "mesh/gltf_tinygltf.h"
#include "mesh/tangents.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <malloc.h>
#include <sys/stat.h>
#include <unistd.h>

enum { REPEAT = 3 };

static void report(const char *what, double seconds, size_t triangles)
{
    printf("%-34s %8.3f s  %7.2f Mtri/s\n", what, seconds, (double)triangles / seconds / 1e6);
}

static int fail(const mb_error *err)
{
    fprintf(stderr, "bench_gltf: %s\n", err->message);
    return 1;
}

static int export_part(long want, const char *dir)
{
    int n = (int)ceil(sqrt((double)(want > 2 ? want : 2) / 2.0));
    mb_error err = {{0}};
    mb_mesh plane;
    if (mb_fixture_plane(n, &plane, NULL, &err) != MB_OK)
        return fail(&err);
    if (plane.normals) { /* time the welded-normal path the bake's low polys usually take */
        free(plane.normals);
        plane.normals = NULL;
    }
    const size_t nt = plane.triangle_count;
    printf("plane %d x %d quads: %zu triangles, %zu vertices\n", n, n, nt, plane.vertex_count);

    float *vn = malloc(3 * plane.vertex_count * sizeof *vn), *cn = malloc(9 * nt * sizeof *cn),
          *ct = malloc(12 * nt * sizeof *ct);
    double t0 = mb_seconds_now();
    if (mb_mesh_welded_normals(&plane, vn, &err) != MB_OK)
        return fail(&err);
    double t1 = mb_seconds_now();
    for (size_t c = 0; c < 3 * nt; ++c)
        memcpy(cn + 3 * c, vn + 3 * (size_t)plane.indices[c], 3 * sizeof(float));
    if (mb_mesh_corner_tangents(&plane, cn, ct, &err) != MB_OK)
        return fail(&err);
    double t2 = mb_seconds_now();
    report("welded normals", t1 - t0, nt);
    report("tangents", t2 - t1, nt);
    free(vn), free(cn), free(ct);

    char glb[4096], gltf[4096];
    snprintf(glb, sizeof glb, "%s/bench_gltf.glb", dir);
    snprintf(gltf, sizeof gltf, "%s/bench_gltf.gltf", dir);
    mb_gltf_export_options o = {0};
    o.binary = 1;
    t0 = mb_seconds_now();
    if (mb_gltf_export(glb, &plane, &o, &err) != MB_OK)
        return fail(&err);
    t1 = mb_seconds_now();
    o.binary = 0;
    if (mb_gltf_export(gltf, &plane, &o, &err) != MB_OK)
        return fail(&err);
    t2 = mb_seconds_now();
    report("mb_gltf_export .glb (all stages)", t1 - t0, nt);
    report("mb_gltf_export .gltf + .bin", t2 - t1, nt);
    struct stat st;
    if (stat(glb, &st) == 0)
        printf("%-34s %8.1f MB (%.1f bytes/triangle)\n", "glb size", st.st_size / 1e6, (double)st.st_size / (double)nt);

    mb_mesh back;
    t0 = mb_seconds_now();
    if (mb_gltf_load_mesh(glb, &back, &err) != MB_OK)
        return fail(&err);
    t1 = mb_seconds_now();
    report("mb_gltf_load_mesh .glb", t1 - t0, nt);
    printf("%-34s %8zu triangles, %zu vertices\n", "loaded back", back.triangle_count, back.vertex_count);
    printf("%-34s %8.1f MB\n", "peak RSS (whole process)", (double)mb_peak_rss_bytes() / 1e6);
    mb_mesh_free(&back);
    mb_mesh_free(&plane);
    remove(glb);
    remove(gltf);
    char bin[4096];
    snprintf(bin, sizeof bin, "%s/bench_gltf.bin", dir);
    remove(bin);
    return 0;
}

/* Seconds to read the whole file with read() into memory the process already touched. */
static double raw_read_seconds(const char *path, unsigned char *buf, size_t size)
{
    int fd = open(path, O_RDONLY);
    if (fd < 0)
        return -1;
    double t0 = mb_seconds_now();
    size_t got = 0;
    while (got < size) {
        ssize_t k = read(fd, buf + got, size - got);
        if (k <= 0)
            break;
        got += (size_t)k;
    }
    double t1 = mb_seconds_now();
    close(fd);
    return got == size ? t1 - t0 : -1;
}

/* Returns freed heap memory to the system (glibc) and restarts this process's peak resident set
 * (VmHWM) from its current size, so the peak that follows is the load's own and not the
 * generator's (Linux: clear_refs 5). */
static int reset_peak_rss(void)
{
    malloc_trim(0);
    FILE *f = fopen("/proc/self/clear_refs", "w");
    int ok = f && fputs("5", f) >= 0;
    if (f)
        ok = fclose(f) == 0 && ok;
    return ok;
}

/* This process's peak resident set (VmHWM) in MB. */
static double peak_rss_mb(void)
{
    FILE *f = fopen("/proc/self/status", "r");
    char line[256];
    double kb = 0;
    while (f && fgets(line, sizeof line, f))
        if (sscanf(line, "VmHWM: %lf kB", &kb) == 1)
            break;
    if (f)
        fclose(f);
    return kb / 1024.0 * 1.048576;
}

static void rate(const char *what, double seconds, double bytes, size_t triangles, double raw)
{
    printf("%-34s %8.3f s  %8.1f MB/s  %6.2f Mtri/s  %5.1fx raw read\n", what, seconds, bytes / seconds / 1e6,
           (double)triangles / seconds / 1e6, seconds / raw);
}

static int load_part(const char *path)
{
    mb_error err = {{0}};
    struct stat st;
    if (stat(path, &st) != 0) {
        fprintf(stderr, "bench_gltf: %s: cannot stat\n", path);
        return 1;
    }
    const size_t size = (size_t)st.st_size;
    const int peak_known = reset_peak_rss();
    const double rss0 = peak_rss_mb();
    double best_load = 1e30, best_shim = 1e30, best_raw = 1e30;
    size_t nt = 0, nv = 0;
    for (int k = 0; k < REPEAT; ++k) {
        mb_mesh m;
        double t0 = mb_seconds_now();
        if (mb_mesh_load(path, NULL, &m, &err) != MB_OK)
            return fail(&err);
        double t1 = mb_seconds_now();
        nt = m.triangle_count, nv = m.vertex_count;
        mb_mesh_free(&m);
        best_load = t1 - t0 < best_load ? t1 - t0 : best_load;
    }
    const double rss_load = peak_rss_mb(); /* before anything else here touches memory */
    unsigned char *buf = malloc(size ? size : 1);
    if (!buf)
        return 1;
    memset(buf, 1, size); /* page faults are not part of the read */
    for (int k = 0; k < REPEAT; ++k) {
        double s = raw_read_seconds(path, buf, size);
        if (s < 0) {
            fprintf(stderr, "bench_gltf: %s: cannot read\n", path);
            return 1;
        }
        best_raw = s < best_raw ? s : best_raw;
    }
    free(buf);
    for (int k = 0; k < REPEAT; ++k) {
        mb_mesh m;
        double t0 = mb_seconds_now();
        if (mb_gltf_load_mesh(path, &m, &err) != MB_OK)
            return fail(&err);
        double t1 = mb_seconds_now();
        mb_mesh_free(&m);
        best_shim = t1 - t0 < best_shim ? t1 - t0 : best_shim;
    }
    printf("glb: %s, %.1f MB, %zu triangles, %zu vertices (best of %d)\n", path, size / 1e6, nt, nv, REPEAT);
    printf("%-34s %8.3f s  %8.1f MB/s\n", "raw read() of the file", best_raw, size / best_raw / 1e6);
    rate("mb_mesh_load .glb (+ validation)", best_load, (double)size, nt, best_raw);
    rate("mb_gltf_load_mesh .glb", best_shim, (double)size, nt, best_raw);
    if (peak_known)
        printf("%-34s %8.1f MB above the %.1f MB before it (%.1f bytes/triangle)\n", "mb_mesh_load peak RSS",
               rss_load - rss0, rss0, (rss_load - rss0) * 1e6 / (double)(nt ? nt : 1));
    else
        printf("%-34s unknown (/proc/self/clear_refs not writable)\n", "mb_mesh_load peak RSS");
    return 0;
}

/* Writes the sculpt GLB, frees everything that built it, and times its loading. */
static int glb_part(size_t triangles, const char *dir)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/bench_gltf_sculpt-%ld.glb", dir, (long)getpid());
    mb_error err = {{0}};
    mb_mesh high;
    double t0 = mb_seconds_now();
    if (mb_fixture_sculpt(triangles, NULL, &high, &err) != MB_OK)
        return fail(&err);
    high.normals = malloc(3 * high.vertex_count * sizeof(float));
    if (!high.normals || mb_mesh_vertex_normals(&high, high.normals, &err) != MB_OK ||
        mb_mesh_save(path, &high, &err) != MB_OK) {
        mb_mesh_free(&high);
        return fail(&err);
    }
    printf("sculpt glb: %zu triangles, %zu vertices, POSITION + NORMAL + u32 indices, written in %.2f s\n",
           high.triangle_count, high.vertex_count, mb_seconds_now() - t0);
    mb_mesh_free(&high);
    int r = load_part(path);
    remove(path);
    return r;
}

int main(int argc, char **argv)
{
    if (argc == 3 && !strcmp(argv[1], "--load"))
        return load_part(argv[2]);
    long want = argc > 1 ? atol(argv[1]) : 1000000;
    const char *tmp = getenv("TMPDIR");
    const char *dir = argc > 2 ? argv[2] : (tmp && *tmp ? tmp : "/tmp");
    long glb_triangles = argc > 3 ? atol(argv[3]) : 4020000;
    int r = want > 0 ? export_part(want, dir) : 0;
    if (r == 0 && glb_triangles > 0)
        r = glb_part((size_t)glb_triangles, dir);
    return r;
}
