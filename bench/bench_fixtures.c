/* bench_fixtures.c - how long the large fixtures take to build and how much memory they hold,
 * since benchmarks of the baker build 4M-triangle sculpts on every run. Prints figures only.
 * usage: bench_fixtures [TRIANGLES...]   (default 1000000 4000000) */
#include "fixtures.h"

#include <stdio.h>
#include <stdlib.h>

static size_t mesh_bytes(const mb_mesh *m)
{
    return m->vertex_count * (3 * sizeof(double) + (m->normals ? 3 * sizeof(float) : 0)) +
           m->triangle_count * (3 * sizeof(uint32_t) + (m->uvs ? 6 * sizeof(float) : 0));
}

static int run(const char *name, size_t triangles)
{
    mb_mesh high;
    mb_error err = {{0}};
    double t0 = mb_seconds_now();
    mb_result r = name[1] == 'c' ? mb_fixture_sculpt(triangles, NULL, &high, &err)
                                 : mb_fixture_spheres(triangles, 0.05, NULL, &high, &err);
    double t1 = mb_seconds_now();
    if (r != MB_OK) {
        fprintf(stderr, "bench_fixtures: %s\n", err.message);
        return 1;
    }
    printf("%-8s %10zu triangles %9zu vertices  build %6.3f s  %7.1f Mtri/s  arrays %7.1f MB "
           "(%.1f B/tri)  peak RSS %7.1f MB\n",
           name, high.triangle_count, high.vertex_count, t1 - t0, high.triangle_count / (t1 - t0) * 1e-6,
           mesh_bytes(&high) / 1e6, (double)mesh_bytes(&high) / high.triangle_count, mb_peak_rss_bytes() / 1e6);
    mb_mesh_free(&high);
    return 0;
}

int main(int argc, char **argv)
{
    size_t sizes[16] = {1000000, 4000000};
    int n = 2;
    if (argc > 1) {
        n = 0;
        for (int i = 1; i < argc && n < 16; ++i) {
            char *end = NULL;
            unsigned long long v = strtoull(argv[i], &end, 10);
            if (!end || *end || v < 12) {
                fprintf(stderr, "usage: bench_fixtures [TRIANGLES...]\n");
                return 2;
            }
            sizes[n++] = (size_t)v;
        }
    }
    for (int i = 0; i < n; ++i)
        if (run("sculpt", sizes[i]) || run("spheres", sizes[i]))
            return 1;
    return 0;
}
