/* bench_gltf.c - throughput of the glTF path on a plane of about TRIANGLES triangles with UVs.
 *
 * usage: bench_gltf [TRIANGLES] [DIR]   (default 1000000 triangles, $TMPDIR or /tmp)
 *
 * Times, in one process: welded normals + MikkTSpace-compatible tangents, mb_gltf_export to
 * .glb and to .gltf + .bin (vertex splitting, tinygltf serialisation, atomic rename), and
 * mb_gltf_load_mesh of the .glb. Prints wall seconds and million triangles per second for each,
 * the file size, and the process's peak RSS at the end. */
#define _POSIX_C_SOURCE 200809L
#include "maskbake.h"
#include "fixtures.h"
#include "mesh/gltf_tinygltf.h"
#include "mesh/tangents.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static void report(const char *what, double seconds, size_t triangles)
{
    printf("%-34s %8.3f s  %7.2f Mtri/s\n", what, seconds, (double)triangles / seconds / 1e6);
}

static int fail(const mb_error *err)
{
    fprintf(stderr, "bench_gltf: %s\n", err->message);
    return 1;
}

int main(int argc, char **argv)
{
    long want = argc > 1 ? atol(argv[1]) : 1000000;
    const char *tmp = getenv("TMPDIR");
    const char *dir = argc > 2 ? argv[2] : (tmp && *tmp ? tmp : "/tmp");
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
